/* cmd_fit_plan.c - `pitchlab fit --plan [FILE] [--step LABEL] [--list]`: the study plan of
 * fit_plan.h (the report's fits, or those a plan file names), run once and stored. */
#include <stdlib.h>
#include <string.h>

#include "cmd/cli.h"
#include "base/db.h"
#include "fit/fit_plan.h"

static char *read_all(const char *path, pl_err *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        pl_fail(err, PL_EIO, "%s: cannot open the plan file", path);
        return NULL;
    }
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
        if (len + 1 < cap)
            break;
        char *nb = cap > (64u << 20) ? NULL : realloc(buf, cap * 2);
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (!buf) {
        pl_fail(err, PL_ENOMEM, "%s: plan file too large", path);
        return NULL;
    }
    if (bad) {
        free(buf);
        pl_fail(err, PL_EIO, "%s: read error", path);
        return NULL;
    }
    buf[len] = '\0';
    if (strlen(buf) != len) {
        free(buf);
        pl_fail(err, PL_EMALFORMED, "%s: a NUL byte in the plan file", path);
        return NULL;
    }
    return buf;
}

int cmd_fit_plan(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *only = NULL;
    if (cmd_cli_take_value(&argc, argv, "--step", &only, err) < 0)
        return PL_EUSAGE;
    int list = cmd_cli_take_flag(&argc, argv, "--list");
    (void)cmd_cli_take_flag(&argc, argv, "--plan");
    int rc = cmd_cli_no_more_options(argc, argv, "fit --plan", err);
    if (rc)
        return rc;
    if (argc > 2)
        return pl_fail(err, PL_EUSAGE, "fit --plan takes at most one plan FILE (see: pitchlab help fit)");
    const char *file = argc == 2 ? argv[1] : NULL;
    char *text = NULL;
    if (file && !(text = read_all(file, err)))
        return err->code;
    fit_plan_step *steps = calloc(FIT_PLAN_MAX_STEPS, sizeof *steps);
    size_t n = 0;
    if (!steps)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    else if (file)
        rc = fit_plan_parse(text, file, steps, FIT_PLAN_MAX_STEPS, &n, err);
    else
        rc = fit_plan_builtin(steps, FIT_PLAN_MAX_STEPS, &n, err);
    if (!rc && n == 0)
        rc = pl_fail(err, PL_EUSAGE, "%s names no `-- fit:` or `-- compare:` step", file ? file : "the report's plan");
    if (!rc && list) {
        for (size_t i = 0; i < n; i++) {
            const fit_plan_step *s = &steps[i];
            if (s->compare)
                fprintf(ctx->out, "%-24s compare %s by %s within %s (from %s)  [%s]\n", s->label, s->outcome, s->by,
                        s->group, s->view, s->source);
            else
                fprintf(ctx->out, "%-24s fit %s (from %s)  [%s]\n", s->label, s->formula, s->view, s->source);
        }
        free(steps);
        free(text);
        return PL_OK;
    }
    if (!rc && only) {
        int found = 0;
        for (size_t i = 0; i < n; i++)
            found |= !strcmp(steps[i].label, only);
        if (!found)
            rc = pl_fail(err, PL_ENOTFOUND, "the plan has no step %s (see: pitchlab fit --plan --list)", only);
    }
    sqlite3 *db = NULL;
    if (!rc)
        rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    if (!rc)
        rc = fit_plan_prepare(db, text, file, err);
    fit_plan_stats st = {0};
    if (!rc) {
        rc = fit_plan_run(db, steps, n, only, ctx->msg, &st, err);
        if (rc == PL_OK || rc == PL_EPARTIAL)
            fprintf(ctx->out, "plan %s: %zu steps fitted, %zu not fitted%s\n", file ? file : "(the report's)", st.run,
                    st.failed, st.failed ? " (reasons above)" : "");
    }
    db_close(db);
    free(steps);
    free(text);
    return rc;
}
