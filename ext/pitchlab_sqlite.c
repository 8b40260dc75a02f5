/* pitchlab_sqlite.c - the loadable SQLite extension build/rel/pitchlab_sqlite.so: registers
 * pitchlab's SQL functions (src/base/blob_sql.h: pitchlab_series, pitchlab_resolve,
 * pitchlab_pack, pitchlab_shard, the table-valued pitchlab_points) in any SQLite client, so
 * that the views which read stored series (cycle, cycle_moment, cycle_load and the views
 * over them) work in the sqlite3 shell,
 * R (RSQLite) or Python:
 *   sqlite3 study.db '.load build/rel/pitchlab_sqlite' 'SELECT * FROM cycle LIMIT 3'
 * Built by `make` from this file with src/base/blob_sql.c, blob.c and shard.c compiled for
 * the extension (PITCHLAB_SQLITE_EXTENSION: every sqlite3_* call through the host's API
 * table, so it works in a client that carries its own SQLite, as RSQLite does). */
#include "base/blob_sql.h"
SQLITE_EXTENSION_INIT1

/* The entry point SQLite derives from the file name pitchlab_sqlite.so. */
int sqlite3_pitchlabsqlite_init(sqlite3 *db, char **errmsg, const sqlite3_api_routines *api);

int sqlite3_pitchlabsqlite_init(sqlite3 *db, char **errmsg, const sqlite3_api_routines *api)
{
    SQLITE_EXTENSION_INIT2(api);
    int rc = blob_sql_register(db);
    if (rc != SQLITE_OK && errmsg)
        *errmsg = sqlite3_mprintf("pitchlab_sqlite: registering the pitchlab_* functions failed (%d)", rc);
    return rc;
}
