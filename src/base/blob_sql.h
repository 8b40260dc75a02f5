/* blob_sql.h - the SQL functions over stored series (blob.h) that pitchlab registers on every
 * connection and the loadable extension (ext/pitchlab_sqlite.c) registers in any SQLite
 * client (the sqlite3 shell, R's RSQLite, Python's sqlite3), so that the views reading
 * stored series work there too:
 *   pitchlab_series(blob)          the number of values
 *   pitchlab_series(blob, i)       value i (row-major, frames x columns), NULL where missing
 *   pitchlab_series(blob, i, ref)  the same for a BLOB stored relative to ref (blob_encode_ref)
 *   pitchlab_resolve(blob, ref)    a relative BLOB rewritten to stand alone (others unchanged)
 *   pitchlab_pack(columns, row, v1, ...)  aggregate: rows packed into one stored series
 *   pitchlab_points(blob, columns, points [, ref])  table-valued: the series as `points` rows
 *                                  (point, v0, v1, ...), as the cycle views read it
 *   pitchlab_shard(key, n)         the shard (1..n) of a pitcher code or path (shard.h) */
#ifndef PITCHLAB_BLOB_SQL_H
#define PITCHLAB_BLOB_SQL_H
#ifdef PITCHLAB_SQLITE_EXTENSION
#include <sqlite3ext.h>
#else
#include <sqlite3.h>
#endif

/* Registers the functions on db; SQLITE_OK or SQLite's error code. */
int blob_sql_register(sqlite3 *db);

#endif
