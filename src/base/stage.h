/* stage.h - what every stage module shares besides db.h: a table of the statements it
 * prepares from the compiled-in SQL files, binding by parameter name, and all model
 * parameters read in one query (ARCHITECTURE.md "What the first build taught").
 *
 * A stage names its SQL files in an array whose indices are its own enum, opens the table
 * once, looks statements up by index (or by name), and closes the table once; it binds by
 * the ":name" of the SQL text with one rule for every type (below); it reads model_param
 * once into a stage_params and asks it for each constant by name, an absent or unusable
 * constant failing with an error that names it. */
#ifndef PITCHLAB_STAGE_H
#define PITCHLAB_STAGE_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"

/* ---- the statement table ------------------------------------------------------------------ */

typedef struct stage_sql stage_sql;

/* Prepares every statement of each compiled-in file names[i] (a path as in embedded_sql.h,
 * "sql/queries/dyn_trials.sql"; a NULL name leaves entry i empty, for a statement the stage
 * does not need this run) into a table the caller closes with stage_sql_close.  A file that
 * is not compiled in is PL_ENOTFOUND, one that holds no statement or fails to prepare is
 * PL_EDB, each naming the file; on failure nothing stays prepared and *out is NULL. */
int stage_sql_open(sqlite3 *db, const char *const *names, size_t n, stage_sql **out, pl_err *err)
    __attribute__((warn_unused_result));

/* The first (usually the only) statement of entry i; NULL when the entry is empty or i is out
 * of range.  The table owns it: reset it, never finalize it. */
sqlite3_stmt *stage_sql_get(const stage_sql *t, size_t i);

/* The number of statements of entry i (0 when empty), and the k-th of them (NULL past the
 * end), for files that hold a sequence of statements run in order (deletions, stores). */
size_t stage_sql_count(const stage_sql *t, size_t i);
sqlite3_stmt *stage_sql_at(const stage_sql *t, size_t i, size_t k);

/* The first statement of the entry whose file is `name`, given as its path or as its base
 * name without ".sql" ("dyn_trials"); NULL when the table has none. */
sqlite3_stmt *stage_sql_named(const stage_sql *t, const char *name);

/* Finalizes every statement of the table and frees it; accepts NULL. */
void stage_sql_close(stage_sql *t);

/* Prepares the one statement of compiled-in file `name` for a statement used once; the
 * caller finalizes it.  Errors as stage_sql_open's. */
int stage_prepare(sqlite3 *db, const char *name, sqlite3_stmt **st, pl_err *err) __attribute__((warn_unused_result));

/* ---- binding by name ---------------------------------------------------------------------- */

/* Each binds to the parameter written `name` in the SQL text (":trial_id"; the name includes
 * its prefix character) and returns SQLite's status: SQLITE_RANGE when the statement has no
 * such parameter (a mistake in the stage, which a test of the stage catches), SQLITE_NOMEM.
 * The one rule for missing values: a real that is not finite (NaN marks a missing value)
 * and a text that is NULL or empty bind NULL (db_bind_real, db_bind_text); SQLite takes a
 * copy of texts and series. */
int stage_bind_int(sqlite3_stmt *st, const char *name, long long v);
int stage_bind_real(sqlite3_stmt *st, const char *name, double v);
int stage_bind_text(sqlite3_stmt *st, const char *name, const char *s);
int stage_bind_null(sqlite3_stmt *st, const char *name);
/* n = frames x columns values as a stored series (db_bind_series, blob.h's layout). */
int stage_bind_series(sqlite3_stmt *st, const char *name, const double *v, size_t n, size_t columns);

/* Steps a fully bound statement that returns no rows to completion, resets it and clears its
 * bindings; *rowid (may be NULL) gets the connection's last inserted row id on success.
 * PL_EDB naming `what` when the step fails. */
int stage_step(sqlite3 *db, sqlite3_stmt *st, const char *what, long long *rowid, pl_err *err)
    __attribute__((warn_unused_result));

/* ---- model parameters --------------------------------------------------------------------- */

typedef struct stage_params stage_params;

/* Reads every row of model_param in one query, and the parameter set's digest
 * (db_param_set_hash), into a lookup the caller closes with stage_params_close.  Later
 * changes to the table are not seen: a stage reads its parameters once per run. */
int stage_params_open(sqlite3 *db, stage_params **out, pl_err *err) __attribute__((warn_unused_result));

/* Frees the lookup; accepts NULL. */
void stage_params_close(stage_params *p);

/* The value of numeric parameter `name` into *v; PL_EDATA "model parameter NAME is missing
 * or not a finite number" when it is absent, a text parameter, or not finite. */
int stage_param(const stage_params *p, const char *name, double *v, pl_err *err) __attribute__((warn_unused_result));

/* The text of choice parameter `name` into buf (truncated to n - 1 bytes); PL_EDATA "model
 * parameter NAME is missing or not text" when it is absent or numeric. */
int stage_param_text(const stage_params *p, const char *name, char *buf, size_t n, pl_err *err)
    __attribute__((warn_unused_result));

/* The text of choice parameter `name`, or NULL when it is absent or numeric, for an optional
 * one; valid until stage_params_close. */
const char *stage_param_str(const stage_params *p, const char *name);

/* Is there a numeric parameter `name` (finite or not)? */
int stage_param_has(const stage_params *p, const char *name);

/* The digest of the parameter set read (db_param_set_hash: 32 hex digits and a NUL). */
const char *stage_param_hash(const stage_params *p);

#endif
