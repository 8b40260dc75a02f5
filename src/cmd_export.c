/* cmd_export.c - `pitchlab export --trial ID --csv`: a trial's full-rate kinematics as CSV
 * on standard output (compute_kin_export_csv; the columns of issue 4).  The dynamics issue
 * adds moment columns. */
#include <stdlib.h>

#include "cli.h"
#include "compute_kin.h"
#include "db.h"

int cmd_export(cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial = NULL;
    int csv = cli_take_flag(&argc, argv, "--csv");
    if (cli_take_value(&argc, argv, "--trial", &trial, err) < 0)
        return PL_EUSAGE;
    int rc = cli_no_more_options(argc, argv, "export", err);
    if (rc)
        return rc;
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "export takes no arguments, not \"%s\" (see: pitchlab help export)", argv[1]);
    if (!trial)
        return pl_fail(err, PL_EUSAGE, "export needs --trial ID (see: pitchlab help export)");
    if (!csv)
        return pl_fail(err, PL_EUSAGE, "export writes CSV only: give --csv (see: pitchlab help export)");
    char *end;
    long long id = strtoll(trial, &end, 10);
    if (*end || end == trial || id < 1)
        return pl_fail(err, PL_EUSAGE, "--trial takes a trial id (a positive number), not \"%s\"", trial);
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), 0, &db, err)))
        return rc;
    rc = compute_kin_export_csv(db, id, ctx->out, err);
    db_close(db);
    return rc;
}
