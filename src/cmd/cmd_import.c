/* cmd_import.c - `pitchlab import c3d|trials|subjects|markers|table` (see ingest.h). */
#include <stdlib.h>
#include <string.h>

#include "cmd/cli.h"
#include "base/db.h"
#include "ingest/ingest.h"

static int import_c3d(cmd_cli_ctx *ctx, sqlite3 *db, int argc, char **argv, int trc, pl_err *err)
{
    ingest_options o = {.msg = ctx->msg, .progress = 1, .trc = trc};
    const char *pattern = NULL, *jobs = NULL, *shard = NULL;
    o.replace = cmd_cli_take_flag(&argc, argv, "--replace");
    o.accept_damaged = cmd_cli_take_flag(&argc, argv, "--accept-damaged");
    if (cmd_cli_take_value(&argc, argv, "--name-pattern", &pattern, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--jobs", &jobs, err) < 0 || cmd_cli_take_value(&argc, argv, "--shard", &shard, err) < 0)
        return PL_EUSAGE;
    if (shard && cmd_cli_parse_shard("--shard", shard, &o.shard, err))
        return PL_EUSAGE;
    int rc = cmd_cli_no_more_options(argc, argv, "import", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc < 2)
        return pl_fail(err, PL_EUSAGE, "import %s needs at least one file or directory (see: pitchlab help import)",
                       trc ? "trc" : "c3d");
    o.name_pattern = pattern;
    if (jobs && (rc = cmd_cli_parse_jobs("--jobs", jobs, &o.jobs, err)))
        return rc;
    ingest_stats st;
    rc = ingest_c3d(db, argv + 1, argc - 1, &o, &st, err);
    if (rc == PL_OK || rc == PL_EPARTIAL)
        fprintf(ctx->out, "%zu files: %zu imported, %zu replaced, %zu unchanged, %zu changed (not replaced), %zu failed%s",
                st.files, st.imported, st.replaced, st.unchanged, st.changed, st.failed, o.shard.n ? "" : "\n");
    if ((rc == PL_OK || rc == PL_EPARTIAL) && o.shard.n)
        fprintf(ctx->out, ", %zu in other shards or of no known pitcher\n", st.outside_shard);
    if (rc == PL_EPARTIAL)
        pl_fail(err, PL_EPARTIAL, "%zu of %zu files were not imported (listed above; also in table import_error)",
                st.failed + st.changed, st.files);
    return rc;
}

int cmd_import(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    if (argc < 2) {
        fputs(cmd_cli_find("import")->usage, ctx->out);
        return PL_EUSAGE;
    }
    const char *what = argv[1];
    int known = !strcmp(what, "c3d") || !strcmp(what, "trc") || !strcmp(what, "trials") || !strcmp(what, "subjects") ||
                !strcmp(what, "markers") || !strcmp(what, "table");
    if (!known)
        return pl_fail(err, PL_EUSAGE, "import takes c3d, trc, trials, subjects, markers or table, not \"%s\" (see: pitchlab help import)", what);
    sqlite3 *db;
    int rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    if (rc)
        return rc;
    size_t n = 0;
    if (!strcmp(what, "c3d") || !strcmp(what, "trc")) {
        rc = import_c3d(ctx, db, argc - 1, argv + 1, !strcmp(what, "trc"), err);
    } else {
        const char *map_name = NULL, *shard_text = NULL;
        shard_spec shard = {0, 0};
        int sub_argc = argc - 1;
        char **sub_argv = argv + 1;
        if (!strcmp(what, "markers") && cmd_cli_take_value(&sub_argc, sub_argv, "--name", &map_name, err) < 0)
            rc = PL_EUSAGE;
        if (!rc && (!strcmp(what, "trials") || !strcmp(what, "subjects")) &&
            (cmd_cli_take_value(&sub_argc, sub_argv, "--shard", &shard_text, err) < 0 ||
             (shard_text && cmd_cli_parse_shard("--shard", shard_text, &shard, err))))
            rc = PL_EUSAGE;
        if (!rc)
            rc = cmd_cli_no_more_options(sub_argc, sub_argv, "import", err);
        if (!rc)
            cmd_cli_end_options(&sub_argc, sub_argv);
        int want = !strcmp(what, "table") ? 3 : 2;
        if (!rc && sub_argc != want)
            rc = pl_fail(err, PL_EUSAGE, "import %s takes %s (see: pitchlab help import)", what,
                         want == 3 ? "NAME FILE.csv" : "one FILE.csv");
        if (!rc) {
            if (!strcmp(what, "trials"))
                rc = ingest_trials_csv_to(db, sub_argv[1], &shard, ctx->msg, &n, err);
            else if (!strcmp(what, "subjects"))
                rc = ingest_subjects_csv_to(db, sub_argv[1], &shard, ctx->msg, &n, err);
            else if (!strcmp(what, "markers"))
                rc = ingest_markers_csv(db, sub_argv[1], map_name, &n, err);
            else
                rc = ingest_table_csv(db, sub_argv[1], sub_argv[2], &n, err);
            if (!rc)
                fprintf(ctx->out, "%s: %zu rows imported\n", sub_argv[want - 1], n);
        }
    }
    db_close(db);
    return rc;
}
