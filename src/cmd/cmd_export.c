/* cmd_export.c - `pitchlab export`: stored trials as long-format CSV (full rate or pitch
 * cycle, one trial, a list or a view) or as OpenSim files (.trc markers, .mot joint angles,
 * .sto net moments) for one trial; export.h has the columns and layouts. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd/cli.h"
#include "base/db.h"
#include "export/export.h"

/* Parses "1,2,7" (ids separated by commas or blanks) into a new array. */
static int parse_list(const char *text, long long **ids, size_t *n, pl_err *err)
{
    *ids = NULL;
    *n = 0;
    size_t cap = 0;
    const char *p = text;
    while (*p) {
        while (*p == ',' || *p == ' ')
            p++;
        if (!*p)
            break;
        const char *e = p;
        while (*e && *e != ',' && *e != ' ')
            e++;
        char buf[32];
        long long id;
        if ((size_t)(e - p) >= sizeof buf) {
            free(*ids);
            return pl_fail(err, PL_EUSAGE, "--trials takes trial ids separated by commas, not \"%s\"", text);
        }
        snprintf(buf, sizeof buf, "%.*s", (int)(e - p), p);
        int rc = cmd_cli_parse_id("--trials", buf, &id, err);
        if (rc) {
            free(*ids);
            return rc;
        }
        if (*n == cap) {
            cap = cap ? 2 * cap : 16;
            long long *nv = realloc(*ids, cap * sizeof *nv);
            if (!nv) {
                free(*ids);
                return pl_fail(err, PL_ENOMEM, "out of memory");
            }
            *ids = nv;
        }
        (*ids)[(*n)++] = id;
        p = e;
    }
    if (*n == 0)
        return pl_fail(err, PL_EUSAGE, "--trials takes at least one trial id");
    return PL_OK;
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

int cmd_export(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial = NULL, *trials = NULL, *view = NULL, *model = NULL, *format = NULL, *outpath = NULL;
    int csv = cmd_cli_take_flag(&argc, argv, "--csv");
    int cycle = cmd_cli_take_flag(&argc, argv, "--cycle");
    int all = cmd_cli_take_flag(&argc, argv, "--all-columns");
    if (cmd_cli_take_value(&argc, argv, "--trial", &trial, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--trials", &trials, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--view", &view, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--model", &model, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--format", &format, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--out", &outpath, err) < 0)
        return PL_EUSAGE;
    int rc = cmd_cli_no_more_options(argc, argv, "export", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "export takes no arguments, not \"%s\" (see: pitchlab help export)", argv[1]);
    if (!trial && !trials && !view)
        return pl_fail(err, PL_EUSAGE, "export needs --trial ID, --trials LIST or --view V (see: pitchlab help export)");
    if (!!trial + !!trials + !!view > 1)
        return pl_fail(err, PL_EUSAGE, "export takes one of --trial, --trials and --view");
    if (!format && !csv)
        return pl_fail(err, PL_EUSAGE, "export needs a format: give --csv or --format csv|trc|mot|sto "
                                       "(see: pitchlab help export)");
    if (!format)
        format = "csv";
    if (csv && strcmp(format, "csv"))
        return pl_fail(err, PL_EUSAGE, "--csv and --format %s disagree", format);
    int is_csv = !strcmp(format, "csv");
    if (!is_csv && strcmp(format, "trc") && strcmp(format, "mot") && strcmp(format, "sto"))
        return pl_fail(err, PL_EUSAGE, "--format takes csv, trc, mot or sto, not \"%s\"", format);
    if (!is_csv && !trial)
        return pl_fail(err, PL_EUSAGE, "--format %s writes one trial: give --trial ID", format);
    if (!is_csv && (cycle || all))
        return pl_fail(err, PL_EUSAGE, "--cycle and --all-columns go with --format csv");
    if (model && (!strcmp(format, "trc") || !strcmp(format, "mot")))
        return pl_fail(err, PL_EUSAGE, "--model goes with --format csv or sto (a .%s file holds no moments)", format);
    if (model && strcmp(model, "lagrange") && strcmp(model, "newton"))
        return pl_fail(err, PL_EUSAGE, "unknown model \"%s\" (lagrange or newton)", model);
    long long one = 0, *ids = NULL;
    size_t n = 0;
    if (trial) {
        if ((rc = cmd_cli_parse_id("--trial", trial, &one, err)))
            return rc;
    } else if (trials && (rc = parse_list(trials, &ids, &n, err))) {
        return rc;
    }
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_READONLY, &db, err))) {
        free(ids);
        return rc;
    }
    if (view && (rc = export_view_trials(db, view, &ids, &n, err))) {
        db_close(db);
        return rc;
    }
    FILE *out = ctx->out;
    char *tmp = NULL;
    if (outpath) {
        size_t len = strlen(outpath) + 32;
        tmp = malloc(len);
        if (!tmp) {
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
        } else {
            snprintf(tmp, len, "%s.tmp.%ld", outpath, (long)getpid());
            if (!(out = fopen(tmp, "w")))
                rc = pl_fail(err, PL_EIO, "%s: cannot create the output file", outpath);
        }
    }
    if (!rc) {
        if (is_csv) {
            export_options o = {.trials = trial ? &one : ids, .n_trials = trial ? 1 : n, .model = model,
                                .cycle = cycle, .all_columns = all, .msg = ctx->msg};
            rc = export_csv(db, &o, out, err);
        } else if (!strcmp(format, "trc")) {
            rc = export_trc(db, one, outpath ? base_name(outpath) : NULL, out, err);
        } else if (!strcmp(format, "mot")) {
            rc = export_mot(db, one, out, err);
        } else {
            rc = export_sto(db, one, model, out, err);
        }
    }
    if (outpath && out && out != ctx->out) {
        int bad = fclose(out) != 0;
        if (!rc && bad)
            rc = pl_fail(err, PL_EIO, "%s: writing failed", outpath);
        /* A batch with trials left out still writes the others. */
        if ((rc == PL_OK || rc == PL_EPARTIAL) && rename(tmp, outpath) != 0)
            rc = pl_fail(err, PL_EIO, "%s: cannot move the output into place", outpath);
        if (rc != PL_OK && rc != PL_EPARTIAL)
            remove(tmp);
    }
    free(tmp);
    free(ids);
    db_close(db);
    return rc;
}
