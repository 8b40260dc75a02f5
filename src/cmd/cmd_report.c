/* cmd_report.c - `pitchlab report --out DIR`: the report's tables and figures (report.h). */
#include "cmd/cli.h"
#include "base/db.h"
#include "report.h"

int cmd_report(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *out = NULL;
    if (cmd_cli_take_value(&argc, argv, "--out", &out, err) < 0)
        return PL_EUSAGE;
    int echo = cmd_cli_take_flag(&argc, argv, "--print");
    int no_pdf = cmd_cli_take_flag(&argc, argv, "--no-pdf");
    int rc = cmd_cli_no_more_options(argc, argv, "report", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (!out || argc > 1)
        return pl_fail(err, PL_EUSAGE, "report takes --out DIR (see: pitchlab help report)");
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_READONLY, &db, err)))
        return rc;
    report_options o = {.out_dir = out, .msg = ctx->msg, .progress = 1, .echo = echo ? ctx->out : NULL, .no_pdf = no_pdf};
    report_stats st;
    rc = report_write(db, &o, &st, err);
    db_close(db);
    if (!rc)
        fprintf(ctx->out, "%s/report.html%s: %d tables (%d empty), %d figures, %d fits read\n", out,
                st.pdf ? " and report.pdf" : "", st.tables, st.tables_empty, st.figures, st.fits);
    return rc;
}
