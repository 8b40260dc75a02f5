/* cmd_check.c - `pitchlab check`: is the database sound?  SQLite's PRAGMA integrity_check
 * first (pages, indexes, b-trees), then the project's invariants
 * (sql/queries/check_invariants.sql: every trial's markers and channels present, BLOB
 * lengths equal to frames x record size, results newer than their inputs), each reporting
 * its first violation; the first problem found is the command's error (exit 1).  A sound
 * database lists the import warnings its trials carry (sql/queries/check_warnings.sql):
 * those that lose nothing, and the data lost by files imported with --accept-damaged; then the
 * inputs an import refused (table import_error) by category, each with its latest five
 * (sql/queries/check_import_errors.sql). */
#include <stdio.h>
#include <string.h>

#include "cmd/cli.h"
#include "base/db.h"

/* SQLite's own check: "ok", or the first of its messages as the problem. */
static int integrity(sqlite3 *db, const char *path, pl_err *err)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, NULL) != SQLITE_OK)
        return db_fail(db, "integrity_check", err);
    int r = sqlite3_step(st);
    int rc = PL_OK;
    if (r == SQLITE_ROW) {
        const char *t = (const char *)sqlite3_column_text(st, 0);
        if (!t || strcmp(t, "ok") != 0) {
            /* One line: SQLite's report may span several. */
            char line[600];
            snprintf(line, sizeof line, "%s", t ? t : "?");
            for (char *c = line; *c; c++)
                if (*c == '\n' || *c == '\r')
                    *c = ' ';
            rc = pl_fail(err, PL_EDB, "%s is damaged: %s (integrity_check; restore a copy)", path, line);
        }
    } else {
        rc = db_fail(db, "integrity_check", err);
    }
    sqlite3_finalize(st);
    return rc;
}

/* Runs every statement of check_invariants.sql; the first row any returns is the problem. */
static int invariants(sqlite3 *db, const char *path, int *checked, pl_err *err)
{
    const char *tail = db_query_text("sql/queries/check_invariants.sql");
    if (!tail)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/check_invariants.sql");
    *checked = 0;
    while (*tail) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(db, tail, -1, &st, &tail) != SQLITE_OK)
            return db_fail(db, "check_invariants.sql", err);
        if (!st)
            continue;
        int r = sqlite3_step(st);
        int rc = PL_OK;
        if (r == SQLITE_ROW) {
            const char *t = (const char *)sqlite3_column_text(st, 0);
            rc = pl_fail(err, PL_EDATA, "%s: %s", path, t ? t : "an invariant does not hold");
        } else if (r != SQLITE_DONE) {
            rc = db_fail(db, "check_invariants.sql", err);
        }
        sqlite3_finalize(st);
        if (rc)
            return rc;
        (*checked)++;
    }
    return PL_OK;
}

static int list_warnings(cmd_cli_ctx *ctx, sqlite3 *db, size_t *n_warned, size_t *n_damaged, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, db_query_text("sql/queries/check_warnings.sql"), &st, err);
    if (rc)
        return rc;
    *n_warned = *n_damaged = 0;
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(st, 0);
        const char *path = (const char *)sqlite3_column_text(st, 1);
        const char *w = (const char *)sqlite3_column_text(st, 2);
        const char *d = (const char *)sqlite3_column_text(st, 3);
        if (d) {
            (*n_damaged)++;
            fprintf(ctx->out, "trial %lld (%s): imported damaged (--accept-damaged), lost: %s\n", id, path, d);
        } else if (w) {
            (*n_warned)++;
            fprintf(ctx->out, "trial %lld (%s): warnings that lose nothing: %s\n", id, path, w);
        }
    }
    if (r != SQLITE_DONE)
        rc = db_fail(db, "listing import warnings", err);
    sqlite3_finalize(st);
    return rc;
}

/* The refused inputs by category: "import errors, CATEGORY: N" and the latest five rows. */
static int list_import_errors(cmd_cli_ctx *ctx, sqlite3 *db, size_t *n_errors, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, db_query_text("sql/queries/check_import_errors.sql"), &st, err);
    if (rc)
        return rc;
    *n_errors = 0;
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        const char *cat = (const char *)sqlite3_column_text(st, 0);
        long long n = sqlite3_column_int64(st, 1), k = sqlite3_column_int64(st, 2);
        const char *file = (const char *)sqlite3_column_text(st, 3);
        const char *msg = (const char *)sqlite3_column_text(st, 4);
        if (k == 1) {
            *n_errors += (size_t)n;
            fprintf(ctx->out, "import errors, %s: %lld%s\n", cat && *cat ? cat : "no category (recorded before 019)", n,
                    n > 5 ? " (the latest 5; all in table import_error)" : "");
        }
        /* A CSV problem's message starts with its file already. */
        if (file && msg && strncmp(msg, file, strlen(file)) == 0)
            fprintf(ctx->out, "  %s\n", msg);
        else
            fprintf(ctx->out, "  %s: %s\n", file ? file : "?", msg ? msg : "?");
    }
    if (r != SQLITE_DONE)
        rc = db_fail(db, "listing import errors", err);
    sqlite3_finalize(st);
    return rc;
}

int cmd_check(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    int rc = cmd_cli_no_more_options(argc, argv, "check", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "check takes no arguments; the database is --db PATH (see: pitchlab help check)");
    const char *path = db_default_path(ctx->db_path);
    sqlite3 *db;
    if ((rc = db_open(path, DB_OPEN_READONLY, &db, err)))
        return rc;
    int checked = 0;
    size_t warned = 0, damaged = 0, refused = 0;
    rc = integrity(db, path, err);
    if (!rc)
        rc = invariants(db, path, &checked, err);
    if (!rc)
        rc = list_warnings(ctx, db, &warned, &damaged, err);
    if (!rc)
        rc = list_import_errors(ctx, db, &refused, err);
    db_close(db);
    if (!rc)
        fprintf(ctx->out, "%s: sound (integrity_check ok, %d invariants hold); %zu trials with warnings that lose "
                          "nothing, %zu imported damaged; %zu import errors\n",
                path, checked, warned, damaged, refused);
    return rc;
}
