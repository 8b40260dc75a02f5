/* stage.c - the stage helper of stage.h: statement table, binding by name, model
 * parameters in one read. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/stage.h"

/* ---- the statement table ------------------------------------------------------------------ */

typedef struct stage_entry {
    const char *name;          /* the file's path (the caller's string), NULL when empty */
    sqlite3_stmt **st;
    size_t n;
} stage_entry;

struct stage_sql {
    stage_entry *e;
    size_t n;
};

/* Prepares every statement of the text of `name` into e. */
static int prepare_file(sqlite3 *db, const char *name, stage_entry *e, pl_err *err)
{
    const char *tail = db_query_text(name);
    if (!tail)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    size_t cap = 0;
    while (*tail) {
        const char *sql = tail;
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(db, sql, -1, &st, &tail) != SQLITE_OK) {
            char text[900];
            db_error_text(db, sqlite3_extended_errcode(db), text, sizeof text);
            return pl_fail(err, PL_EDB, "%s: preparing \"%.60s...\": %s", name, sql, text);
        }
        if (!st)
            continue;           /* only comments or white space remained */
        if (e->n == cap) {
            size_t c = cap ? 2 * cap : 1;
            sqlite3_stmt **v = realloc(e->st, c * sizeof *v);
            if (!v) {
                sqlite3_finalize(st);
                return pl_fail(err, PL_ENOMEM, "out of memory preparing %s", name);
            }
            e->st = v;
            cap = c;
        }
        e->st[e->n++] = st;
    }
    if (e->n == 0)
        return pl_fail(err, PL_EDB, "%s holds no SQL statement", name);
    return PL_OK;
}

int stage_sql_open(sqlite3 *db, const char *const *names, size_t n, stage_sql **out, pl_err *err)
{
    *out = NULL;
    stage_sql *t = calloc(1, sizeof *t);
    if (!t || !(t->e = calloc(n ? n : 1, sizeof *t->e))) {
        free(t);
        return pl_fail(err, PL_ENOMEM, "out of memory for a statement table");
    }
    t->n = n;
    for (size_t i = 0; i < n; i++) {
        if (!names[i])
            continue;
        t->e[i].name = names[i];
        int rc = prepare_file(db, names[i], &t->e[i], err);
        if (rc) {
            stage_sql_close(t);
            return rc;
        }
    }
    *out = t;
    return PL_OK;
}

sqlite3_stmt *stage_sql_get(const stage_sql *t, size_t i)
{
    return stage_sql_at(t, i, 0);
}

size_t stage_sql_count(const stage_sql *t, size_t i)
{
    return t && i < t->n ? t->e[i].n : 0;
}

sqlite3_stmt *stage_sql_at(const stage_sql *t, size_t i, size_t k)
{
    return k < stage_sql_count(t, i) ? t->e[i].st[k] : NULL;
}

/* Does path ("sql/queries/dyn_trials.sql") name the file `name` (itself or "dyn_trials")? */
static int names_file(const char *path, const char *name)
{
    if (!strcmp(path, name))
        return 1;
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    size_t len = strlen(name);
    return !strncmp(base, name, len) && !strcmp(base + len, ".sql");
}

sqlite3_stmt *stage_sql_named(const stage_sql *t, const char *name)
{
    for (size_t i = 0; t && i < t->n; i++)
        if (t->e[i].name && names_file(t->e[i].name, name))
            return stage_sql_get(t, i);
    return NULL;
}

void stage_sql_close(stage_sql *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->n; i++) {
        for (size_t k = 0; k < t->e[i].n; k++)
            sqlite3_finalize(t->e[i].st[k]);
        free(t->e[i].st);
    }
    free(t->e);
    free(t);
}

int stage_prepare(sqlite3 *db, const char *name, sqlite3_stmt **st, pl_err *err)
{
    *st = NULL;
    const char *sql = db_query_text(name);
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    return db_prepare(db, sql, st, err);
}

/* ---- binding by name ---------------------------------------------------------------------- */

static int index_of(sqlite3_stmt *st, const char *name)
{
    return sqlite3_bind_parameter_index(st, name);
}

int stage_bind_int(sqlite3_stmt *st, const char *name, long long v)
{
    return sqlite3_bind_int64(st, index_of(st, name), v);
}

int stage_bind_real(sqlite3_stmt *st, const char *name, double v)
{
    int i = index_of(st, name);
    return isfinite(v) ? sqlite3_bind_double(st, i, v) : sqlite3_bind_null(st, i);
}

int stage_bind_text(sqlite3_stmt *st, const char *name, const char *s)
{
    int i = index_of(st, name);
    return s && *s ? sqlite3_bind_text(st, i, s, -1, SQLITE_TRANSIENT) : sqlite3_bind_null(st, i);
}

int stage_bind_null(sqlite3_stmt *st, const char *name)
{
    return sqlite3_bind_null(st, index_of(st, name));
}

int stage_bind_series(sqlite3_stmt *st, const char *name, const double *v, size_t n, size_t columns)
{
    int i = index_of(st, name);
    return i ? db_bind_series(st, i, v, n, columns) : SQLITE_RANGE;
}

int stage_step(sqlite3 *db, sqlite3_stmt *st, const char *what, long long *rowid, pl_err *err)
{
    int rc = sqlite3_step(st) == SQLITE_DONE ? PL_OK : db_fail(db, what, err);
    if (!rc && rowid)
        *rowid = sqlite3_last_insert_rowid(db);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return rc;
}

/* ---- model parameters --------------------------------------------------------------------- */

typedef struct stage_param_row {
    char *name;
    char *text;                /* NULL for a numeric parameter */
    double value;
} stage_param_row;

struct stage_params {
    stage_param_row *row;      /* sorted by name (strcmp) */
    size_t n;
    char hash[33];
};

static int cmp_row(const void *a, const void *b)
{
    return strcmp(((const stage_param_row *)a)->name, ((const stage_param_row *)b)->name);
}

static const stage_param_row *find(const stage_params *p, const char *name)
{
    stage_param_row key = {.name = (char *)name};
    return p && name ? bsearch(&key, p->row, p->n, sizeof *p->row, cmp_row) : NULL;
}

int stage_params_open(sqlite3 *db, stage_params **out, pl_err *err)
{
    *out = NULL;
    stage_params *p = calloc(1, sizeof *p);
    if (!p)
        return pl_fail(err, PL_ENOMEM, "out of memory reading model_param");
    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT name, value, text_value FROM model_param", &st, err);
    size_t cap = 0;
    int s = SQLITE_DONE;
    while (!rc && (s = sqlite3_step(st)) == SQLITE_ROW) {
        if (p->n == cap) {
            size_t c = cap ? 2 * cap : 256;
            stage_param_row *v = realloc(p->row, c * sizeof *v);
            if (!v) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory reading model_param");
                break;
            }
            p->row = v;
            cap = c;
        }
        stage_param_row *r = &p->row[p->n];
        const char *name = (const char *)sqlite3_column_text(st, 0);
        const char *text = (const char *)sqlite3_column_text(st, 2);
        r->name = strdup(name ? name : "");
        r->text = NULL;
        r->value = sqlite3_column_double(st, 1);
        int numeric = sqlite3_column_type(st, 1) != SQLITE_NULL;
        if (r->name && !numeric)
            r->text = strdup(text ? text : "");
        if (!r->name || (!numeric && !r->text)) {
            free(r->name);
            rc = pl_fail(err, PL_ENOMEM, "out of memory reading model_param");
            break;
        }
        p->n++;
    }
    if (!rc && s != SQLITE_DONE)
        rc = db_fail(db, "reading model_param", err);
    sqlite3_finalize(st);
    if (!rc) {
        qsort(p->row, p->n, sizeof *p->row, cmp_row);
        rc = db_param_set_hash(db, p->hash, err);
    }
    if (rc) {
        stage_params_close(p);
        return rc;
    }
    *out = p;
    return PL_OK;
}

void stage_params_close(stage_params *p)
{
    if (!p)
        return;
    for (size_t i = 0; i < p->n; i++) {
        free(p->row[i].name);
        free(p->row[i].text);
    }
    free(p->row);
    free(p);
}

int stage_param(const stage_params *p, const char *name, double *v, pl_err *err)
{
    const stage_param_row *r = find(p, name);
    if (!r || r->text || !isfinite(r->value))
        return pl_fail(err, PL_EDATA, "model parameter %s is missing or not a finite number", name);
    *v = r->value;
    return PL_OK;
}

int stage_param_text(const stage_params *p, const char *name, char *buf, size_t n, pl_err *err)
{
    const char *s = stage_param_str(p, name);
    if (!s)
        return pl_fail(err, PL_EDATA, "model parameter %s is missing or not text", name);
    snprintf(buf, n, "%s", s);
    return PL_OK;
}

const char *stage_param_str(const stage_params *p, const char *name)
{
    const stage_param_row *r = find(p, name);
    return r ? r->text : NULL;
}

int stage_param_has(const stage_params *p, const char *name)
{
    const stage_param_row *r = find(p, name);
    return r && !r->text;
}

const char *stage_param_hash(const stage_params *p)
{
    return p->hash;
}
