/* cmd_merge.c - `pitchlab merge SHARD.db... --into ALL.db` (merge.h). */
#include "cmd/cli.h"
#include "base/db.h"
#include "ingest/merge.h"

int cmd_merge(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *into = NULL;
    if (cmd_cli_take_value(&argc, argv, "--into", &into, err) < 0)
        return PL_EUSAGE;
    int rc = cmd_cli_no_more_options(argc, argv, "merge", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (!into || argc < 2)
        return pl_fail(err, PL_EUSAGE, "merge needs shard databases and --into TARGET.db (see: pitchlab help merge)");
    sqlite3 *db;
    if ((rc = db_open(into, DB_OPEN_CREATE, &db, err)))
        return rc;
    for (int i = 1; !rc && i < argc; i++) {
        ingest_merge_stats st;
        rc = ingest_merge_database(db, argv[i], &st, err);
        if (!rc)
            fprintf(ctx->out, "%s: %zu rows copied, %zu already there, %zu tables\n", argv[i], st.copied,
                    st.matched, st.tables);
    }
    db_close(db);
    return rc;
}
