/* db.c - opening, migrating and marking a pitchlab database (see db.h).
 *
 * Migrations are the schema/NNN_*.sql files compiled into the binary (embedded_sql.h).
 * Each runs in its own transaction together with the PRAGMA user_version that records it,
 * so a crash between migrations leaves a database at a well-defined version.  The views of
 * sql/ are dropped and re-created whenever the concatenated text of those files changes
 * (its hash is kept in meta), so a new binary brings its views without a migration. */
#include "base/db.h"
#include "base/blob.h"
#include "base/blob_sql.h"
#include "base/shard.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "base/embedded_sql.h"
#include "base/hash.h"

/* Busy timeout: a second process writing the same database waits this long for the lock. */
#define DB_BUSY_TIMEOUT_MS 60000

const char *db_default_path(const char *opt)
{
    if (opt && *opt)
        return opt;
    const char *env = getenv("PITCHLAB_DB");
    return env && *env ? env : "pitchlab.db";
}

/* The first "page N" in the text of PRAGMA quick_check(1), 0 when it names none. */
static long damaged_page(sqlite3 *db)
{
    sqlite3_stmt *st;
    long page = 0;
    if (sqlite3_prepare_v2(db, "PRAGMA quick_check(1)", -1, &st, NULL) != SQLITE_OK)
        return 0;
    if (sqlite3_step(st) == SQLITE_ROW) {
        const char *t = (const char *)sqlite3_column_text(st, 0);
        for (const char *p = t; p && *p && !page; p++)
            if ((*p == 'p' || *p == 'P') && strncmp(p + 1, "age ", 4) == 0)
                page = strtol(p + 5, NULL, 10);
    }
    sqlite3_finalize(st);
    return page;
}

int db_is_damage(int code) { return (code & 0xff) == SQLITE_CORRUPT || (code & 0xff) == SQLITE_NOTADB; }

int db_error_text(sqlite3 *db, int code, char *buf, size_t n)
{
    int primary = code & 0xff;
    const char *file = db ? sqlite3_db_filename(db, "main") : NULL;
    if (!file || !*file)
        file = "the database";
    if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB) {
        long page = damaged_page(db);
        char where[48] = "";
        if (page > 0)
            snprintf(where, sizeof where, " (page %ld)", page);
        snprintf(buf, n, "%s is damaged%s: run `pitchlab check`, restore a copy", file, where);
        return PL_EDB;
    }
    const char *msg = db ? sqlite3_errmsg(db) : "no connection";
    int e = db ? sqlite3_system_errno(db) : 0;
    struct rlimit fs;
    if ((primary == SQLITE_IOERR || primary == SQLITE_FULL) && getrlimit(RLIMIT_FSIZE, &fs) == 0 &&
        fs.rlim_cur != RLIM_INFINITY) {
        /* SQLite does not always keep errno (a short write past the limit reads as a full
         * disk or an I/O error), so the limit is named when one is set. */
        snprintf(buf, n, "%s (%s: the file-size limit (ulimit -f) is %llu bytes)", msg, file,
                 (unsigned long long)fs.rlim_cur);
    } else if ((primary == SQLITE_IOERR || primary == SQLITE_FULL || primary == SQLITE_CANTOPEN) && e != 0) {
        char why[128];
        if (strerror_r(e, why, sizeof why) != 0)
            snprintf(why, sizeof why, "error %d", e);
        snprintf(buf, n, "%s (%s: %s)", msg, file, why);
    } else if (primary == SQLITE_READONLY) {
        snprintf(buf, n, "%s (%s is read-only: check its permissions, its folder's and the mount)", msg, file);
    } else {
        snprintf(buf, n, "%s", msg);
    }
    return PL_EDB;
}

int db_fail(sqlite3 *db, const char *what, pl_err *err)
{
    char text[900];
    db_error_text(db, db ? sqlite3_extended_errcode(db) : SQLITE_MISUSE, text, sizeof text);
    return pl_fail(err, PL_EDB, "%s: %s", what, text);
}

int db_exec(sqlite3 *db, const char *sql, const char *what, pl_err *err)
{
    char *msg = NULL;
    int rc = sqlite3_exec(db, sql, NULL, NULL, &msg);
    if (rc != SQLITE_OK) {
        int primary = rc & 0xff;
        if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB || primary == SQLITE_IOERR || primary == SQLITE_FULL ||
            primary == SQLITE_READONLY) {
            char text[900];
            db_error_text(db, sqlite3_extended_errcode(db), text, sizeof text);
            pl_fail(err, PL_EDB, "%s: %s", what, text);
        } else {
            pl_fail(err, PL_EDB, "%s: %s", what, msg ? msg : sqlite3_errmsg(db));
        }
        sqlite3_free(msg);
        return PL_EDB;
    }
    return PL_OK;
}

int db_prepare(sqlite3 *db, const char *sql, sqlite3_stmt **st, pl_err *err)
{
    if (sqlite3_prepare_v2(db, sql, -1, st, NULL) != SQLITE_OK) {
        *st = NULL;
        char text[900];
        db_error_text(db, sqlite3_extended_errcode(db), text, sizeof text);
        return pl_fail(err, PL_EDB, "preparing \"%.60s...\": %s", sql, text);
    }
    return PL_OK;
}

/* Attempts at BEGIN IMMEDIATE answered SQLITE_BUSY_SNAPSHOT while no statement of the
 * connection reads: the failed attempt released the stale snapshot, so another starts fresh. */
#define DB_BEGIN_SNAPSHOT_RETRIES 3

int db_begin(sqlite3 *db, pl_err *err)
{
    for (int attempt = 0;; attempt++) {
        if (sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL) == SQLITE_OK)
            return PL_OK;
        if (sqlite3_extended_errcode(db) != SQLITE_BUSY_SNAPSHOT)
            return db_fail(db, "begin", err);
        /* The busy timeout cannot help: the connection's read snapshot is older than another
         * process's commit and cannot become a write transaction. */
        for (sqlite3_stmt *s = sqlite3_next_stmt(db, NULL); s; s = sqlite3_next_stmt(db, s))
            if (sqlite3_stmt_busy(s))
                return pl_fail(err, PL_EDB, "begin: a statement of this connection is still reading (\"%.60s\"), so "
                                            "its snapshot cannot become a write after another process committed "
                                            "(SQLITE_BUSY_SNAPSHOT); read it to the end or reset it first",
                               sqlite3_sql(s));
        if (attempt >= DB_BEGIN_SNAPSHOT_RETRIES)
            return db_fail(db, "begin", err);
    }
}

int db_quick_check(sqlite3 *db, pl_err *err)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "PRAGMA quick_check(1)", -1, &st, NULL) != SQLITE_OK)
        return db_fail(db, "quick_check", err);
    int r = sqlite3_step(st);
    int ok = r == SQLITE_ROW && sqlite3_column_text(st, 0) && !strcmp((const char *)sqlite3_column_text(st, 0), "ok");
    int code = r == SQLITE_ROW ? SQLITE_CORRUPT : sqlite3_extended_errcode(db);
    sqlite3_finalize(st);
    if (ok)
        return PL_OK;
    char text[900];
    db_error_text(db, db_is_damage(code) ? code : SQLITE_CORRUPT, text, sizeof text);
    return pl_fail(err, PL_EDB, "%s", text);
}

int db_commit(sqlite3 *db, pl_err *err) { return db_exec(db, "COMMIT", "commit", err); }

void db_rollback(sqlite3 *db)
{
    if (db && !sqlite3_get_autocommit(db))
        sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
}

void db_close(sqlite3 *db)
{
    if (db)
        sqlite3_close_v2(db);
}

/* The NNN of "schema/NNN_name.sql", or -1 for other names. */
static int migration_number(const char *name)
{
    if (strncmp(name, "schema/", 7) != 0)
        return -1;
    char *end;
    long v = strtol(name + 7, &end, 10);
    return (end != name + 7 && *end == '_' && v > 0 && v < 100000) ? (int)v : -1;
}

int db_schema_version(void)
{
    int v = 0;
    for (size_t i = 0; i < embedded_sql_count; i++) {
        int n = migration_number(embedded_sql_files[i].name);
        if (n > v)
            v = n;
    }
    return v;
}

void db_bulk_writes(sqlite3 *db, int on)
{
    int pages = 1000;
    sqlite3_stmt *st;
    if (on && sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &st, NULL) == SQLITE_OK) {
        int size = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int(st, 0) : 0;
        sqlite3_finalize(st);
        pages = size > 0 ? DB_BULK_CHECKPOINT_BYTES / size : DB_BULK_CHECKPOINT_BYTES / 16384;
    }
    sqlite3_wal_autocheckpoint(db, pages);
}

static int pragma_int(sqlite3 *db, const char *sql, int *out, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, sql, &st, err);
    if (rc)
        return rc;
    if (sqlite3_step(st) == SQLITE_ROW) {
        *out = sqlite3_column_int(st, 0);
        rc = PL_OK;
    } else {
        rc = db_fail(db, sql, err);
    }
    sqlite3_finalize(st);
    return rc;
}

static int apply_migrations(sqlite3 *db, int from, pl_err *err)
{
    int target = db_schema_version();
    for (int v = from + 1; v <= target; v++) {
        for (size_t i = 0; i < embedded_sql_count; i++) {
            if (migration_number(embedded_sql_files[i].name) != v)
                continue;
            char pragma[64];
            snprintf(pragma, sizeof pragma, "PRAGMA user_version = %d", v);
            int rc = db_begin(db, err);
            if (!rc)
                rc = db_exec(db, embedded_sql_files[i].text, embedded_sql_files[i].name, err);
            if (!rc)
                rc = db_exec(db, pragma, "recording the schema version", err);
            if (!rc)
                rc = db_commit(db, err);
            if (rc) {
                db_rollback(db);
                return rc;
            }
        }
    }
    return PL_OK;
}

/* A view file: directly in sql/ (sql/queries/ holds statements the stages run by name). */
static int is_view_file(const char *name) { return strncmp(name, "sql/", 4) == 0 && !strchr(name + 4, '/'); }

const char *db_query_text(const char *name)
{
    for (size_t i = 0; i < embedded_sql_count; i++)
        if (strcmp(embedded_sql_files[i].name, name) == 0)
            return embedded_sql_files[i].text;
    return NULL;
}

int db_prepare_script(sqlite3 *db, const char *name, sqlite3_stmt **st, size_t n, pl_err *err)
{
    for (size_t k = 0; k < n; k++)
        st[k] = NULL;
    const char *text = db_query_text(name);
    if (!text)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in %s", name);
    int rc = PL_OK;
    for (size_t k = 0; !rc && k < n; k++)
        while (!rc && !st[k]) {
            if (!*text)
                rc = pl_fail(err, PL_EDB, "%s has fewer than %zu statements", name, n);
            else if (sqlite3_prepare_v2(db, text, -1, &st[k], &text) != SQLITE_OK)
                rc = db_fail(db, name, err);
        }
    if (rc)
        for (size_t k = 0; k < n; k++) {
            sqlite3_finalize(st[k]);
            st[k] = NULL;
        }
    return rc;
}

int db_run_script(sqlite3 *db, const char *name, const char *arg1, pl_err *err)
{
    const char *tail = db_query_text(name);
    if (!tail)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    while (*tail) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(db, tail, -1, &st, &tail) != SQLITE_OK)
            return db_fail(db, name, err);
        if (!st)
            continue;
        if (sqlite3_bind_parameter_count(st) >= 1) {
            if (arg1)
                sqlite3_bind_text(st, 1, arg1, -1, SQLITE_STATIC);
            else
                sqlite3_bind_null(st, 1);
        }
        int s;
        while ((s = sqlite3_step(st)) == SQLITE_ROW)
            ;
        sqlite3_finalize(st);
        if (s != SQLITE_DONE)
            return db_fail(db, name, err);
    }
    return PL_OK;
}

/* Re-creates the views (the .sql files directly in sql/) when their text differs from what the database holds. */
static int install_views(sqlite3 *db, int readonly, pl_err *err)
{
    size_t total = 0;
    for (size_t i = 0; i < embedded_sql_count; i++)
        if (is_view_file(embedded_sql_files[i].name))
            total += strlen(embedded_sql_files[i].text);
    char *all = malloc(total + 1);
    if (!all)
        return pl_fail(err, PL_ENOMEM, "installing views: out of memory");
    size_t at = 0;
    for (size_t i = 0; i < embedded_sql_count; i++)
        if (is_view_file(embedded_sql_files[i].name)) {
            size_t n = strlen(embedded_sql_files[i].text);
            memcpy(all + at, embedded_sql_files[i].text, n);
            at += n;
        }
    all[at] = '\0';
    char hex[33];
    hash128_hex(all, at, hex);
    free(all);

    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT value FROM meta WHERE key = 'views_hash'", &st, err);
    if (rc)
        return rc;
    int same = sqlite3_step(st) == SQLITE_ROW &&
               strcmp((const char *)sqlite3_column_text(st, 0), hex) == 0;
    sqlite3_finalize(st);
    if (same)
        return PL_OK;
    if (readonly)
        return pl_fail(err, PL_ENOTDB, "%s: its views are not this pitchlab's; run `pitchlab init --db %s` once "
                                       "(a read-only command does not change the database)",
                       sqlite3_db_filename(db, "main"), sqlite3_db_filename(db, "main"));

    rc = db_begin(db, err);
    for (size_t i = 0; !rc && i < embedded_sql_count; i++)
        if (is_view_file(embedded_sql_files[i].name))
            rc = db_exec(db, embedded_sql_files[i].text, embedded_sql_files[i].name, err);
    if (!rc) {
        char sql[128];
        snprintf(sql, sizeof sql, "INSERT OR REPLACE INTO meta(key, value) VALUES ('views_hash', '%s')", hex);
        rc = db_exec(db, sql, "recording the views", err);
    }
    if (!rc)
        rc = db_commit(db, err);
    if (rc)
        db_rollback(db);
    return rc;
}

int db_cycle_points(sqlite3 *db, size_t points, pl_err *err)
{
    char sql[200];
    snprintf(sql, sizeof sql,
             "WITH RECURSIVE k(p) AS (SELECT coalesce(max(point), -1) + 1 FROM cycle_point UNION ALL SELECT p + 1 "
             "FROM k WHERE p + 1 < %zu) INSERT OR IGNORE INTO cycle_point (point) SELECT p FROM k WHERE p < %zu",
             points, points);
    return db_exec(db, sql, "extending cycle_point", err);
}

int db_bind_series(sqlite3_stmt *st, int i, const double *v, size_t n, size_t columns)
{
    unsigned char *b;
    size_t len;
    if (blob_encode(v, n, columns, &b, &len) != BLOB_OK)
        return SQLITE_NOMEM;
    return sqlite3_bind_blob64(st, i, b, (sqlite3_uint64)len, free);
}

int db_bind_series_ref(sqlite3_stmt *st, int i, const double *v, size_t n, size_t columns, const void *ref,
                       size_t reflen)
{
    unsigned char *b;
    size_t len;
    if (blob_encode_ref(v, n, columns, ref, reflen, &b, &len) != BLOB_OK)
        return SQLITE_NOMEM;
    return sqlite3_bind_blob64(st, i, b, (sqlite3_uint64)len, free);
}

int db_bind_series_f32(sqlite3_stmt *st, int i, const float *v, size_t n, size_t columns)
{
    unsigned char *b;
    size_t len;
    if (blob_encode_f32(v, n, columns, &b, &len) != BLOB_OK)
        return SQLITE_NOMEM;
    return sqlite3_bind_blob64(st, i, b, (sqlite3_uint64)len, free);
}

int db_bind_bytes(sqlite3_stmt *st, int i, const unsigned char *v, size_t n)
{
    unsigned char *b;
    size_t len;
    if (blob_encode_u8(v, n, &b, &len) != BLOB_OK)
        return SQLITE_NOMEM;
    return sqlite3_bind_blob64(st, i, b, (sqlite3_uint64)len, free);
}

int db_column_series(sqlite3_stmt *st, int col, size_t n, double *out)
{
    return blob_decode(sqlite3_column_blob(st, col), (size_t)sqlite3_column_bytes(st, col), n, out);
}

int db_column_series_ref(sqlite3_stmt *st, int col, int refcol, size_t n, double *out)
{
    return blob_decode_ref(sqlite3_column_blob(st, col), (size_t)sqlite3_column_bytes(st, col),
                           sqlite3_column_blob(st, refcol), (size_t)sqlite3_column_bytes(st, refcol), n, out);
}

int db_column_series_f32(sqlite3_stmt *st, int col, size_t n, float *out)
{
    return blob_decode_f32(sqlite3_column_blob(st, col), (size_t)sqlite3_column_bytes(st, col), n, out);
}

size_t db_column_series_count(sqlite3_stmt *st, int col, size_t bytes_per_legacy_value)
{
    return blob_count(sqlite3_column_blob(st, col), (size_t)sqlite3_column_bytes(st, col), bytes_per_legacy_value);
}

/* Does the file start with the 16 bytes of SQLite's header string? */
static int has_sqlite_magic(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    char b[16];
    int ok = fread(b, 1, sizeof b, f) == sizeof b && memcmp(b, "SQLite format 3", 16) == 0;
    fclose(f);
    return ok;
}

/* Is path, or the folder that must hold its -wal and -shm files, not writable?  Then why
 * says which and the system's reason. */
static int not_writable(const char *path, char *why, size_t n)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *(slash == dir ? slash + 1 : slash) = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    const char *what = NULL;
    int e = 0;
    if (access(path, W_OK) != 0) {
        what = "the file";
        e = errno;
    } else if (access(dir, W_OK) != 0) {
        what = "its folder";
        e = errno;
    }
    if (!what)
        return 0;
    char reason[100];
    if (strerror_r(e, reason, sizeof reason) != 0)
        snprintf(reason, sizeof reason, "error %d", e);
    snprintf(why, n, "%s: %s", what, reason);
    return 1;
}

/* Runs a one-integer PRAGMA; returns SQLite's result code. */
static int pragma_raw(sqlite3 *db, const char *sql, int *out)
{
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(db, sql, -1, &st, NULL);
    if (rc != SQLITE_OK)
        return sqlite3_extended_errcode(db);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW)
        *out = sqlite3_column_int(st, 0);
    else
        rc = sqlite3_extended_errcode(db);
    sqlite3_finalize(st);
    return rc == SQLITE_ROW ? SQLITE_OK : rc;
}

/* Opens path (read-only with DB_OPEN_READONLY, as an immutable file when `immutable`). */
static int open_connection(const char *path, int flags, int immutable, sqlite3 **out, pl_err *err)
{
    sqlite3 *db = NULL;
    int oflags = (flags & DB_OPEN_READONLY) ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
    char *uri = NULL;
    if (immutable) {
        /* file: URI with the path percent-encoded where URI syntax needs it. */
        size_t n = strlen(path);
        uri = malloc(3 * n + 32);
        if (!uri)
            return pl_fail(err, PL_ENOMEM, "%s: out of memory", path);
        size_t k = (size_t)sprintf(uri, "file:");
        for (const unsigned char *p = (const unsigned char *)path; *p; p++)
            k += (size_t)(*p == '%' || *p == '?' || *p == '#' || *p < 0x21 || *p >= 0x7f
                              ? sprintf(uri + k, "%%%02X", *p)
                              : sprintf(uri + k, "%c", *p));
        sprintf(uri + k, "?immutable=1");
        oflags |= SQLITE_OPEN_URI;
    }
    if (!strncmp(path, "file:", 5))
        oflags |= SQLITE_OPEN_URI;
    int rc = sqlite3_open_v2(uri ? uri : path, &db, oflags, NULL);
    free(uri);
    if (rc != SQLITE_OK) {
        char text[900];
        if (db)
            db_error_text(db, sqlite3_extended_errcode(db), text, sizeof text);
        rc = pl_fail(err, PL_EIO, "%s: cannot open: %s", path, db ? text : "out of memory");
        sqlite3_close_v2(db);
        return rc;
    }
    sqlite3_busy_timeout(db, DB_BUSY_TIMEOUT_MS);
    sqlite3_extended_result_codes(db, 1);
    if (blob_sql_register(db) != SQLITE_OK) {
        sqlite3_close_v2(db);
        return pl_fail(err, PL_ENOMEM, "%s: out of memory registering the pitchlab_* SQL functions", path);
    }
    *out = db;
    return PL_OK;
}

int db_open(const char *path, int flags, sqlite3 **out, pl_err *err)
{
    *out = NULL;
    struct stat sb;
    /* A file: URI (file:study.db?mode=ro) is SQLite's to resolve. */
    int uri = strncmp(path, "file:", 5) == 0;
    int exists = uri || stat(path, &sb) == 0;
    if (uri)
        sb.st_mode = 0;
    if (!exists && !(flags & DB_OPEN_CREATE))
        return pl_fail(err, PL_ENOTFOUND, "%s: no such database (create it with: pitchlab init --db %s)", path, path);
    int magic = uri || (exists && S_ISREG(sb.st_mode) && has_sqlite_magic(path));
    if (exists && S_ISREG(sb.st_mode) && sb.st_size > 0 && sb.st_size < 100)
        return magic ? pl_fail(err, PL_EDB, "%s is damaged (cut to %lld bytes): run `pitchlab check`, restore a copy",
                               path, (long long)sb.st_size)
                     : pl_fail(err, PL_ENOTDB, "%s: not an SQLite database", path);

    sqlite3 *db = NULL;
    int rc = open_connection(path, flags, 0, &db, err);
    if (rc)
        return rc;
    int appid = 0, version = 0;
    int prc = pragma_raw(db, "PRAGMA application_id", &appid);
    if (prc != SQLITE_OK && (flags & DB_OPEN_READONLY) && !uri &&
        ((prc & 0xff) == SQLITE_CANTOPEN || (prc & 0xff) == SQLITE_READONLY)) {
        /* A WAL database on a read-only mount (or a file this process may not write) cannot
         * get its shared-memory index: read it as an immutable file, as nothing can change it. */
        sqlite3_close_v2(db);
        db = NULL;
        if ((rc = open_connection(path, flags, 1, &db, err)))
            return rc;
        prc = pragma_raw(db, "PRAGMA application_id", &appid);
    }
    if (prc != SQLITE_OK) {
        /* With SQLite's header string, a file that cannot be read is a damaged database
         * (SQLITE_NOTADB when cut short), unless the system refused it. */
        int p = prc & 0xff;
        int system = p == SQLITE_CANTOPEN || p == SQLITE_READONLY || p == SQLITE_IOERR || p == SQLITE_BUSY ||
                     p == SQLITE_NOMEM || p == SQLITE_PERM;
        char text[900];
        db_error_text(db, system ? prc : SQLITE_CORRUPT, text, sizeof text);
        char why[160];
        if (system && !(flags & DB_OPEN_READONLY) && !uri && not_writable(path, why, sizeof why)) {
            rc = pl_fail(err, PL_EIO,
                         "%s is read-only (%s): this command writes to it; `param list`, `export`, `report` "
                         "and `check` can read it",
                         path, why);
            sqlite3_close_v2(db);
            return rc;
        }
        rc = !magic ? pl_fail(err, PL_ENOTDB, "%s: not an SQLite database", path)
             : system ? pl_fail(err, PL_EDB, "%s: %s", path, text)
                      : pl_fail(err, PL_EDB, "%s", text);
        sqlite3_close_v2(db);
        return rc;
    }
    rc = pragma_int(db, "PRAGMA user_version", &version, err);
    if (!rc && appid == 0 && version == 0) {
        /* A new file, or an empty database: make it a pitchlab database. */
        int ntables = 0;
        rc = pragma_int(db, "SELECT count(*) FROM sqlite_master", &ntables, err);
        if (!rc && ntables > 0)
            rc = pl_fail(err, PL_ENOTDB, "%s: an SQLite database of another application (it has tables but no pitchlab mark)", path);
        if (!rc && (flags & DB_OPEN_READONLY))
            rc = pl_fail(err, PL_ENOTDB, "%s: empty database opened read-only", path);
        if (!rc) {
            /* 16 KiB pages: a marker row (about 3 KB compressed) left a quarter of a 4 KiB page
             * empty, 16 KiB pages hold five; measured on a 1,008-trial cohort, the database
             * shrank from 1.25 to 1.19 times its C3D bytes (8 KiB: 1.34, 64 KiB: 1.29, as
             * the larger rows' last overflow pages then waste more).  It must precede the
             * first write. */
            char sql[96];
            snprintf(sql, sizeof sql, "PRAGMA page_size = 16384; PRAGMA application_id = %d", DB_APPLICATION_ID);
            rc = db_exec(db, sql, "marking the database", err);
            appid = DB_APPLICATION_ID;
        }
    } else if (!rc && appid != DB_APPLICATION_ID) {
        rc = pl_fail(err, PL_ENOTDB, "%s: not a pitchlab database (application_id %d)", path, appid);
    }
    if (!rc && version > db_schema_version())
        rc = pl_fail(err, PL_ENOTDB, "%s: schema version %d is newer than this pitchlab (%d); upgrade pitchlab",
                     path, version, db_schema_version());
    if (!rc && !(flags & DB_OPEN_READONLY))
        rc = db_exec(db, "PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL", "setting WAL mode", err);
    if (!rc)
        rc = db_exec(db, "PRAGMA foreign_keys = ON", "enabling foreign keys", err);
    if (!rc && version < db_schema_version()) {
        if (flags & DB_OPEN_READONLY)
            rc = pl_fail(err, PL_ENOTDB, "%s: schema version %d is older than this pitchlab (%d); open it read-write once to migrate",
                         path, version, db_schema_version());
        else
            rc = apply_migrations(db, version, err);
    }
    if (!rc)
        rc = install_views(db, (flags & DB_OPEN_READONLY) != 0, err);
    if (rc) {
        sqlite3_close_v2(db);
        return rc;
    }
    *out = db;
    return PL_OK;
}

int db_param_double(sqlite3 *db, const char *name, double *value, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT value FROM model_param WHERE name = ?1 AND value IS NOT NULL", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    if (sqlite3_step(st) == SQLITE_ROW) {
        *value = sqlite3_column_double(st, 0);
        rc = PL_OK;
    } else {
        rc = pl_fail(err, PL_ENOTFOUND, "model parameter %s does not exist or is not numeric (see: pitchlab param list)", name);
    }
    sqlite3_finalize(st);
    return rc;
}

int db_param_text(sqlite3 *db, const char *name, char *buf, size_t n, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT text_value FROM model_param WHERE name = ?1 AND text_value IS NOT NULL", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    if (sqlite3_step(st) == SQLITE_ROW) {
        snprintf(buf, n, "%s", (const char *)sqlite3_column_text(st, 0));
        rc = PL_OK;
    } else {
        rc = pl_fail(err, PL_ENOTFOUND, "model parameter %s does not exist or is not a choice (see: pitchlab param list)", name);
    }
    sqlite3_finalize(st);
    return rc;
}

int db_param_set_hash(sqlite3 *db, char buf[33], pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db,
                        "SELECT group_concat(name || '=' || coalesce(printf('%.17g', value), text_value) || unit, ';') "
                        "FROM (SELECT * FROM model_param ORDER BY name)",
                        &st, err);
    if (rc)
        return rc;
    if (sqlite3_step(st) == SQLITE_ROW) {
        const char *s = (const char *)sqlite3_column_text(st, 0);
        hash128_hex(s ? s : "", s ? strlen(s) : 0, buf);
    } else {
        rc = db_fail(db, "hashing model_param", err);
    }
    sqlite3_finalize(st);
    return rc;
}

void db_bind_real(sqlite3_stmt *st, int i, double v)
{
    if (isfinite(v))
        sqlite3_bind_double(st, i, v);
    else
        sqlite3_bind_null(st, i);
}

void db_bind_text(sqlite3_stmt *st, int i, const char *s)
{
    if (s && *s)
        sqlite3_bind_text(st, i, s, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, i);
}

int db_step_reset(sqlite3 *db, sqlite3_stmt *st, const char *what, pl_err *err)
{
    int s = sqlite3_step(st);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return (s == SQLITE_DONE || s == SQLITE_ROW) ? PL_OK : db_fail(db, what, err);
}

int db_relation_exists(sqlite3 *db, const char *name)
{
    sqlite3_stmt *st;
    /* The temp schema too: a study plan's views live there (fit_plan.h). */
    if (sqlite3_prepare_v2(db,
                           "SELECT 1 FROM sqlite_master WHERE type IN ('table', 'view') AND name = ?1 UNION ALL "
                           "SELECT 1 FROM sqlite_temp_master WHERE type IN ('table', 'view') AND name = ?1",
                           -1, &st, NULL) != SQLITE_OK)
        return 0;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    int found = sqlite3_step(st) == SQLITE_ROW;
    sqlite3_finalize(st);
    return found;
}

int db_column_exists(sqlite3 *db, const char *rel, const char *column)
{
    if (!db_relation_exists(db, rel))
        return 0;
    sqlite3_stmt *st;
    /* pragma_table_info takes the relation name as a bound value, so no quoting is needed. */
    if (sqlite3_prepare_v2(db, "SELECT 1 FROM pragma_table_info(?1) WHERE name = ?2", -1, &st, NULL) != SQLITE_OK)
        return 0;
    sqlite3_bind_text(st, 1, rel, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 2, column, -1, SQLITE_STATIC);
    int found = sqlite3_step(st) == SQLITE_ROW;
    sqlite3_finalize(st);
    return found;
}

void db_now(char *buf, size_t n)
{
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(buf, n, "%Y-%m-%dT%H:%M:%SZ", &tm);
}
