/* db.h - opening a pitchlab database and the small SQLite helpers every stage shares.
 *
 * A pitchlab database is an SQLite file marked with PRAGMA application_id = 0x504C4142
 * ("PLAB"), in WAL mode with foreign keys on.  Opening applies, in order and each in its own
 * transaction, every migration schema/NNN_*.sql whose NNN exceeds PRAGMA user_version, then
 * (re)installs the views of sql/ when their text changed.  Only stage modules and this file
 * include sqlite3.h. */
#ifndef PITCHLAB_DB_H
#define PITCHLAB_DB_H
#include <sqlite3.h>
#include <stddef.h>
#include <stdint.h>

#include "base/err.h"

#define DB_APPLICATION_ID 0x504C4142

enum {
    DB_OPEN_CREATE = 1,    /* create the file when it does not exist */
    DB_OPEN_READONLY = 2   /* no migrations; fail when the schema is older than the binary */
};

/* Opens (and with DB_OPEN_CREATE creates) the database at path, migrates it and returns the
 * connection in *out, which the caller closes with db_close.  A file that is an SQLite
 * database of another application, or newer than this binary, is refused (PL_ENOTDB). */
int db_open(const char *path, int flags, sqlite3 **out, pl_err *err) __attribute__((warn_unused_result));

/* Closes a connection; accepts NULL. */
void db_close(sqlite3 *db);

/* The database path a command uses: the --db option when given, else $PITCHLAB_DB, else
 * "pitchlab.db". */
const char *db_default_path(const char *opt);

/* Runs SQL text (several statements) and turns a failure into PL_EDB naming `what`. */
int db_exec(sqlite3 *db, const char *sql, const char *what, pl_err *err) __attribute__((warn_unused_result));

/* A bulk write (an import, the kinematics or the dynamics stage) checkpoints the WAL every
 * DB_BULK_CHECKPOINT_BYTES rather than every 1,000 pages, SQLite's default: each checkpoint
 * syncs, and a trial writes some 30 (kinematics) to 100 (dynamics) pages.  The interval is
 * counted in pages, so db_bulk_writes divides the bytes by the file's page size (db_open gives a
 * new database 16 KiB pages: 4,096 pages; a file made with 4 KiB pages gets 16,384); with
 * on = 0 it restores the default.  The stages run these checkpoints on a thread of their own
 * (base/db_ckpt.h), which falls back to this when it cannot start one. */
#define DB_BULK_CHECKPOINT_BYTES (64 << 20)
void db_bulk_writes(sqlite3 *db, int on);

/* Prepares one statement; on failure fills err (PL_EDB) with SQLite's message. */
int db_prepare(sqlite3 *db, const char *sql, sqlite3_stmt **st, pl_err *err) __attribute__((warn_unused_result));

/* Fills err from the connection's last error, prefixed by `what`; returns PL_EDB.  The text
 * is db_error_text's. */
int db_fail(sqlite3 *db, const char *what, pl_err *err);

/* The one line for SQLite result `code` on db into buf; returns PL_EDB.  A damaged file
 * (SQLITE_CORRUPT, SQLITE_NOTADB) reads "FILE is damaged (page N): run `pitchlab check`,
 * restore a copy" (the page from PRAGMA quick_check when it names one); an I/O error or a
 * full disk adds the file and the system's reason (e.g. "File too large" past ulimit -f);
 * a read-only file says so.  Otherwise SQLite's message. */
int db_error_text(sqlite3 *db, int code, char *buf, size_t n);

/* PRAGMA quick_check: PL_OK, or PL_EDB with db_error_text's "FILE is damaged (page N)"
 * line.  It reads the whole file: a stage runs it once, before it would replace a stored
 * good result with a failure, so that a damaged page is not taken for missing input. */
int db_quick_check(sqlite3 *db, pl_err *err) __attribute__((warn_unused_result));

/* Is code (a result or extended result code) one that means the file is damaged
 * (SQLITE_CORRUPT, SQLITE_NOTADB)?  A stage stops at such an error before it writes. */
int db_is_damage(int code);

/* Transactions.  db_begin starts an IMMEDIATE transaction (the writer lock is taken at once,
 * so a second importer waits instead of failing half way).  A statement of the connection
 * still reading when another process has committed makes SQLite answer SQLITE_BUSY_SNAPSHOT,
 * which no busy timeout waits out: db_begin then fails naming that statement (a stage reads
 * its work list whole before it writes); without one it retries the stale snapshot. */
int db_begin(sqlite3 *db, pl_err *err) __attribute__((warn_unused_result));
int db_commit(sqlite3 *db, pl_err *err) __attribute__((warn_unused_result));
void db_rollback(sqlite3 *db);

/* The text of a compiled-in SQL file ("sql/queries/link_manifest.sql"), or NULL. */
const char *db_query_text(const char *name);

/* Prepares the first n statements of the compiled-in file `name` into st[0..n-1] (the
 * caller finalizes them; on failure none is left prepared).  PL_ENOTFOUND without the file,
 * PL_EDB when it does not prepare or holds fewer than n statements. */
int db_prepare_script(sqlite3 *db, const char *name, sqlite3_stmt **st, size_t n, pl_err *err)
    __attribute__((warn_unused_result));

/* Runs every statement of the compiled-in file `name`, binding arg1 (NULL binds NULL) to
 * parameter ?1 of each statement that has one; rows of SELECTs are discarded. */
int db_run_script(sqlite3 *db, const char *name, const char *arg1, pl_err *err) __attribute__((warn_unused_result));

/* The number schema/ migrations bring a database to (the highest NNN compiled in). */
int db_schema_version(void);

/* The value of a numeric model parameter (PL_ENOTFOUND when it does not exist or is a
 * text parameter). */
int db_param_double(sqlite3 *db, const char *name, double *value, pl_err *err) __attribute__((warn_unused_result));

/* The text of a choice parameter into buf (PL_ENOTFOUND when absent or numeric). */
int db_param_text(sqlite3 *db, const char *name, char *buf, size_t n, pl_err *err) __attribute__((warn_unused_result));

/* A hex digest of every row of model_param (names, values, units), which results store to
 * say which parameter set produced them; buf needs 33 bytes. */
int db_param_set_hash(sqlite3 *db, char buf[33], pl_err *err) __attribute__((warn_unused_result));

/* Binds v to parameter i, or NULL when v is not finite (NaN marks a missing value). */
void db_bind_real(sqlite3_stmt *st, int i, double v);

/* Binds a copy of s to parameter i, or NULL when s is NULL or empty. */
void db_bind_text(sqlite3_stmt *st, int i, const char *s);

/* Steps a fully bound statement that returns no rows (or whose first row is not wanted),
 * then resets it and clears its bindings for the next use; PL_EDB naming `what` on failure. */
int db_step_reset(sqlite3 *db, sqlite3_stmt *st, const char *what, pl_err *err) __attribute__((warn_unused_result));

/* Is `name` an existing table or view of the main or the temp schema (1), else 0. */
int db_relation_exists(sqlite3 *db, const char *name);

/* Is `column` a column of table or view `rel` (1), else 0. */
int db_column_exists(sqlite3 *db, const char *rel, const char *column);

/* Stored per-frame series (blob.h's layout): n = frames x columns values encoded and bound
 * to parameter i (SQLITE_OK, or SQLITE_NOMEM with nothing bound).  _f32 for values that are
 * float32 already (markers, analog), db_bind_bytes for one byte per frame (masks). */
int db_bind_series(sqlite3_stmt *st, int i, const double *v, size_t n, size_t columns);
int db_bind_series_f32(sqlite3_stmt *st, int i, const float *v, size_t n, size_t columns);
int db_bind_bytes(sqlite3_stmt *st, int i, const unsigned char *v, size_t n);
/* db_bind_series relative to a stored reference series (ref, reflen: its BLOB, NULL for
 * none), as blob_encode_ref: read it back with db_column_series_ref. */
int db_bind_series_ref(sqlite3_stmt *st, int i, const double *v, size_t n, size_t columns, const void *ref,
                       size_t reflen);

/* Decodes column col of the current row, a series of exactly n values in any layout blob.h
 * reads, into out[n]; a blob_status (BLOB_OK = 0; blob_strerror says what was wrong). */
int db_column_series(sqlite3_stmt *st, int col, size_t n, double *out) __attribute__((warn_unused_result));
int db_column_series_f32(sqlite3_stmt *st, int col, size_t n, float *out) __attribute__((warn_unused_result));
/* The same for a series that may be stored relative to the BLOB in column refcol. */
int db_column_series_ref(sqlite3_stmt *st, int col, int refcol, size_t n, double *out)
    __attribute__((warn_unused_result));

/* The number of values column col holds (blob_count), (size_t)-1 when none of the layouts. */
size_t db_column_series_count(sqlite3_stmt *st, int col, size_t bytes_per_legacy_value);

/* Makes cycle_point (schema/015_storage.sql) hold 0 .. points - 1, which the cycle views
 * join to give one row per point of a series. */
int db_cycle_points(sqlite3 *db, size_t points, pl_err *err) __attribute__((warn_unused_result));

/* The current UTC time as ISO 8601 ("2026-12-14T17:08:27Z") into buf (21+ bytes). */
void db_now(char *buf, size_t n);

#endif
