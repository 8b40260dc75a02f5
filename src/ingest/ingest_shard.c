/* ingest_shard.c - which files of an import belong to one shard (ingest_int.h, shard.h).
 *
 * The decision is made before any file is read, so N machines that each import their shard
 * of an archive read only their own files.  It needs the file's pitcher: the file-name
 * pattern gives it, or the trial manifest (import the trials CSV first, with the same
 * --shard).  The manifest of a shard holds only its own pitchers' rows, so a file it does not
 * list may be another shard's: such a file is in no shard, and only an import without
 * --shard takes it.  (A trial without a pitcher has no body mass, so no moments either.) */
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "ingest/ingest_int.h"

int ingest_shard_files(sqlite3 *db, const shard_spec *s, const names_pattern *pattern, char **paths, size_t *n,
                       size_t *outside, pl_err *err)
{
    if (!s || s->n == 0)
        return PL_OK;
    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT pitcher_code FROM trial_manifest WHERE path = ?1 AND pitcher_code IS NOT NULL",
                        &st, err);
    if (rc)
        return rc;
    size_t w = 0;
    for (size_t i = 0; i < *n; i++) {
        char *code = ingest_trial_rec_name_pitcher(pattern, paths[i]);
        if (!code) {
            sqlite3_bind_text(st, 1, paths[i], -1, SQLITE_STATIC);
            if (sqlite3_step(st) == SQLITE_ROW)
                code = strdup((const char *)sqlite3_column_text(st, 0));
            sqlite3_reset(st);
        }
        int keep = code && shard_has(s, code);
        free(code);
        if (keep) {
            paths[w++] = paths[i];
        } else {
            free(paths[i]);
            (*outside)++;
        }
    }
    sqlite3_finalize(st);
    *n = w;
    return PL_OK;
}
