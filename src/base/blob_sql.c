/* blob_sql.c - the pitchlab_* SQL functions over stored series (blob_sql.h).  Compiled into
 * libpitchlab.a and, with PITCHLAB_SQLITE_EXTENSION defined, into the loadable extension,
 * where every sqlite3_* call goes through the host's API table. */
#include "base/blob_sql.h"
#ifdef PITCHLAB_SQLITE_EXTENSION
SQLITE_EXTENSION_INIT3
#endif
#include "base/blob.h"
#include "base/shard.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

/* SQL pitchlab_shard(key, n): the partition (1..n) of a pitcher code or path (shard.h), so that
 * a stage's work-list query can keep the trials of one shard; NULL for a NULL key or n < 1. */
static void sql_shard(sqlite3_context *ctx, int argc, sqlite3_value **argv)
{
    (void)argc;
    const unsigned char *key = sqlite3_value_text(argv[0]);
    sqlite3_int64 n = sqlite3_value_int64(argv[1]);
    if (!key || n < 1 || n > SHARD_MAX)
        sqlite3_result_null(ctx);
    else
        sqlite3_result_int(ctx, (int)shard_of((const char *)key, (unsigned)n));
}

/* SQL pitchlab_series(blob, i [, ref]): value i (0-based, row-major frames x columns) of a
 * stored series in any layout blob.h reads, as a REAL; NULL for a NULL BLOB, an i out of
 * range, a missing value or a BLOB that does not decode (a relative one without its
 * reference included).  pitchlab_series(blob) is the number of values.  The views of the
 * cycle curves call it once per column and point, so the connection keeps the last few BLOBs
 * it decoded (a copy of their bytes, the reference's and the values): the points of one
 * series cost one decode. */
typedef struct series_entry {
    unsigned char *bytes, *ref;
    size_t len, reflen, n;
    double *v;
} series_entry;

/* A few entries, so that a query joining the cycle views (a BLOB per view and row, and a
 * Newton-Euler one's reference) still decodes each series once; replaced round-robin. */
#define SERIES_CACHE_N 8
typedef struct series_cache {
    series_entry e[SERIES_CACHE_N];
    size_t next;
} series_cache;

static void series_cache_free(void *p)
{
    series_cache *c = p;
    if (c) {
        for (size_t k = 0; k < SERIES_CACHE_N; k++) {
            free(c->e[k].bytes);
            free(c->e[k].ref);
            free(c->e[k].v);
        }
        free(c);
    }
}

static int same_bytes(const unsigned char *a, size_t alen, const void *b, size_t blen)
{
    return alen == blen && (alen == 0 || memcmp(a, b, alen) == 0);
}

static unsigned char *copy_bytes(const void *b, size_t len)
{
    unsigned char *c = malloc(len ? len : 1);
    if (c && len)
        memcpy(c, b, len);
    return c;
}

static void sql_series(sqlite3_context *ctx, int argc, sqlite3_value **argv)
{
    if (sqlite3_value_type(argv[0]) == SQLITE_NULL) {
        sqlite3_result_null(ctx);
        return;
    }
    const void *b = sqlite3_value_blob(argv[0]);
    size_t len = (size_t)sqlite3_value_bytes(argv[0]);
    size_t n = blob_count(b, len, 8);
    if (n == (size_t)-1 && (n = blob_count(b, len, 4)) == (size_t)-1) {
        sqlite3_result_null(ctx);
        return;
    }
    if (argc == 1) {
        sqlite3_result_int64(ctx, (sqlite3_int64)n);
        return;
    }
    sqlite3_int64 i = sqlite3_value_int64(argv[1]);
    if (sqlite3_value_type(argv[1]) == SQLITE_NULL || i < 0 || (size_t)i >= n) {
        sqlite3_result_null(ctx);
        return;
    }
    const void *ref = NULL;
    size_t reflen = 0;
    if (argc == 3 && blob_is_relative(b, len) && sqlite3_value_type(argv[2]) != SQLITE_NULL) {
        ref = sqlite3_value_blob(argv[2]);
        reflen = (size_t)sqlite3_value_bytes(argv[2]);
    }
    series_cache *c = sqlite3_user_data(ctx);
    series_entry *hit = NULL;
    for (size_t k = 0; k < SERIES_CACHE_N && !hit; k++) {
        series_entry *e = &c->e[k];
        if (e->v && e->n == n && same_bytes(e->bytes, e->len, b, len) && same_bytes(e->ref, e->reflen, ref, reflen))
            hit = e;
    }
    if (!hit) {
        unsigned char *nb = copy_bytes(b, len), *nr = copy_bytes(ref, reflen);
        double *nv = malloc(n * sizeof *nv);
        if (!nb || !nr || !nv) {
            free(nb);
            free(nr);
            free(nv);
            sqlite3_result_error_nomem(ctx);
            return;
        }
        if (blob_decode_ref(b, len, ref, reflen, n, nv) != BLOB_OK) {
            free(nb);
            free(nr);
            free(nv);
            sqlite3_result_null(ctx);
            return;
        }
        hit = &c->e[c->next];
        c->next = (c->next + 1) % SERIES_CACHE_N;
        free(hit->bytes);
        free(hit->ref);
        free(hit->v);
        hit->bytes = nb;
        hit->ref = nr;
        hit->v = nv;
        hit->len = len;
        hit->reflen = reflen;
        hit->n = n;
    }
    if (isfinite(hit->v[i]))
        sqlite3_result_double(ctx, hit->v[i]);
    else
        sqlite3_result_null(ctx);
}

/* SQL pitchlab_resolve(blob, ref): a BLOB stored relative to ref rewritten to stand alone,
 * the same values bit for bit; any other BLOB (or NULL) as it is.  An error when the BLOB is
 * relative and ref is not its reference: the triggers of migration 018 call it before a
 * reference row is deleted or changed, and must not lose the relative row's values. */
static void sql_resolve(sqlite3_context *ctx, int argc, sqlite3_value **argv)
{
    (void)argc;
    const void *b = sqlite3_value_blob(argv[0]);
    size_t len = (size_t)sqlite3_value_bytes(argv[0]);
    if (sqlite3_value_type(argv[0]) == SQLITE_NULL || !blob_is_relative(b, len)) {
        sqlite3_result_value(ctx, argv[0]);
        return;
    }
    unsigned char *out;
    size_t outlen;
    int rc = blob_resolve(b, len, sqlite3_value_blob(argv[1]), (size_t)sqlite3_value_bytes(argv[1]), &out, &outlen);
    if (rc == BLOB_E_NOMEM)
        sqlite3_result_error_nomem(ctx);
    else if (rc != BLOB_OK)
        sqlite3_result_error(ctx, "pitchlab_resolve: the series is stored relative to another reference", -1);
    else
        sqlite3_result_blob64(ctx, out, (sqlite3_uint64)outlen, free);
}

/* SQL aggregate pitchlab_pack(columns, row, v1, ..., v_columns): the rows (0-based row
 * numbers, any order) as one stored series of (largest row + 1) x columns values; a row never
 * given and a NULL are missing (NaN).  Migration 015 packs the per-point cycle rows with it. */
typedef struct pack_state {
    double *v;
    size_t rows, cap, columns;
    int failed;
} pack_state;

static void sql_pack_step(sqlite3_context *ctx, int argc, sqlite3_value **argv)
{
    pack_state *ps = sqlite3_aggregate_context(ctx, sizeof *ps);
    if (!ps)
        return;
    sqlite3_int64 columns = sqlite3_value_int64(argv[0]), row = sqlite3_value_int64(argv[1]);
    if (ps->failed || columns < 1 || columns != argc - 2 || row < 0 || row > 10000000 ||
        (ps->columns && (size_t)columns != ps->columns)) {
        ps->failed = 1;
        return;
    }
    ps->columns = (size_t)columns;
    size_t need = ((size_t)row + 1) * ps->columns;
    if (need > ps->cap) {
        size_t cap = ps->cap ? ps->cap : 64 * ps->columns;
        while (cap < need)
            cap *= 2;
        double *nv = realloc(ps->v, cap * sizeof *nv);
        if (!nv) {
            ps->failed = 1;
            return;
        }
        for (size_t k = ps->cap; k < cap; k++)
            nv[k] = NAN;
        ps->v = nv;
        ps->cap = cap;
    }
    for (size_t c = 0; c < ps->columns; c++)
        ps->v[(size_t)row * ps->columns + c] =
            sqlite3_value_type(argv[2 + c]) == SQLITE_NULL ? NAN : sqlite3_value_double(argv[2 + c]);
    if ((size_t)row + 1 > ps->rows)
        ps->rows = (size_t)row + 1;
}

static void sql_pack_final(sqlite3_context *ctx)
{
    pack_state *ps = sqlite3_aggregate_context(ctx, 0);
    if (ps && ps->failed) {
        sqlite3_result_error(ctx, "pitchlab_pack: takes (columns, row >= 0, then columns values), the same columns "
                                  "in every row", -1);
    } else if (!ps || !ps->rows) {
        sqlite3_result_null(ctx);
    } else {
        unsigned char *b;
        size_t len;
        if (blob_encode(ps->v, ps->rows * ps->columns, ps->columns, &b, &len) != BLOB_OK)
            sqlite3_result_error_nomem(ctx);
        else
            sqlite3_result_blob64(ctx, b, (sqlite3_uint64)len, free);
    }
    if (ps)
        free(ps->v);
}

/* Table-valued pitchlab_points(data, columns, points [, ref]): the stored series `data` of
 * points x columns values (row-major) as `points` rows: point (0 .. points - 1) and v0 ..
 * v<columns - 1>, each exactly pitchlab_series(data, point * columns + k [, ref]) (NULL where
 * that is NULL: a missing or non-finite value, an index past the series, a BLOB that does not
 * decode).  The cycle views read their series through it: one decode and one copy of the
 * BLOB per series instead of a call (with the BLOB's bytes) per point and column.  The last
 * few decoded series are kept, as pitchlab_series keeps them, for queries (the per-trial
 * peaks of moment_summary) that read one series through several subqueries. */
#define POINTS_MAX_COLUMNS 64
enum { POINTS_POINT = 0, POINTS_V0 = 1, POINTS_DATA = POINTS_V0 + POINTS_MAX_COLUMNS, POINTS_NCOL, POINTS_NPOINT, POINTS_REF };

typedef struct points_vtab {
    sqlite3_vtab base;
    series_cache cache;
} points_vtab;

typedef struct points_cursor {
    sqlite3_vtab_cursor base;
    double *v;            /* the decoded values (a copy), or NULL when the BLOB does not decode */
    size_t n, columns;
    sqlite3_int64 point, points;
} points_cursor;

static int points_connect(sqlite3 *db, void *aux, int argc, const char *const *argv, sqlite3_vtab **out, char **err)
{
    (void)aux;
    (void)argc;
    (void)argv;
    (void)err;
    char schema[2048];
    size_t at = (size_t)snprintf(schema, sizeof schema, "CREATE TABLE x(point INTEGER");
    for (int k = 0; k < POINTS_MAX_COLUMNS; k++)
        at += (size_t)snprintf(schema + at, sizeof schema - at, ", v%d REAL", k);
    snprintf(schema + at, sizeof schema - at, ", data HIDDEN, columns HIDDEN, points HIDDEN, ref HIDDEN)");
    int rc = sqlite3_declare_vtab(db, schema);
    if (rc != SQLITE_OK)
        return rc;
    sqlite3_vtab_config(db, SQLITE_VTAB_INNOCUOUS); /* it reads only its arguments: usable in views */
    points_vtab *t = sqlite3_malloc(sizeof *t);
    if (!t)
        return SQLITE_NOMEM;
    memset(t, 0, sizeof *t);
    *out = &t->base;
    return SQLITE_OK;
}

static int points_disconnect(sqlite3_vtab *vt)
{
    points_vtab *t = (points_vtab *)vt;
    for (size_t k = 0; k < SERIES_CACHE_N; k++) {
        free(t->cache.e[k].bytes);
        free(t->cache.e[k].ref);
        free(t->cache.e[k].v);
    }
    sqlite3_free(t);
    return SQLITE_OK;
}

/* data, columns and points are required (as equality constraints: the function's
 * arguments), ref optional; idxNum says whether ref was given. */
static int points_best_index(sqlite3_vtab *vt, sqlite3_index_info *ix)
{
    (void)vt;
    int at[4] = {-1, -1, -1, -1};
    for (int i = 0; i < ix->nConstraint; i++) {
        const struct sqlite3_index_constraint *c = &ix->aConstraint[i];
        if (c->iColumn < POINTS_DATA || c->op != SQLITE_INDEX_CONSTRAINT_EQ)
            continue;
        if (!c->usable)
            return SQLITE_CONSTRAINT;
        at[c->iColumn - POINTS_DATA] = i;
    }
    if (at[0] < 0 || at[1] < 0 || at[2] < 0)
        return SQLITE_CONSTRAINT;
    for (int k = 0; k < 4; k++)
        if (at[k] >= 0) {
            ix->aConstraintUsage[at[k]].argvIndex = k + 1;
            ix->aConstraintUsage[at[k]].omit = 1;
        }
    ix->idxNum = at[3] >= 0;
    ix->estimatedCost = 100.0;
    ix->estimatedRows = 100;
    return SQLITE_OK;
}

static int points_open(sqlite3_vtab *vt, sqlite3_vtab_cursor **out)
{
    (void)vt;
    points_cursor *c = sqlite3_malloc(sizeof *c);
    if (!c)
        return SQLITE_NOMEM;
    memset(c, 0, sizeof *c);
    *out = &c->base;
    return SQLITE_OK;
}

static int points_close(sqlite3_vtab_cursor *cur)
{
    points_cursor *c = (points_cursor *)cur;
    free(c->v);
    sqlite3_free(c);
    return SQLITE_OK;
}

/* The decoded values of b (with ref when b is relative) from the cache or decoded into it;
 * NULL when b does not decode (*nomem set when memory ran out). */
static const series_entry *points_lookup(series_cache *cache, const void *b, size_t len, const void *ref,
                                         size_t reflen, size_t n, int *nomem)
{
    for (size_t k = 0; k < SERIES_CACHE_N; k++) {
        series_entry *e = &cache->e[k];
        if (e->v && e->n == n && same_bytes(e->bytes, e->len, b, len) && same_bytes(e->ref, e->reflen, ref, reflen))
            return e;
    }
    unsigned char *nb = copy_bytes(b, len), *nr = copy_bytes(ref, reflen);
    double *nv = malloc((n ? n : 1) * sizeof *nv);
    if (!nb || !nr || !nv || blob_decode_ref(b, len, ref, reflen, n, nv) != BLOB_OK) {
        *nomem = !nb || !nr || !nv;
        free(nb);
        free(nr);
        free(nv);
        return NULL;
    }
    series_entry *hit = &cache->e[cache->next];
    cache->next = (cache->next + 1) % SERIES_CACHE_N;
    free(hit->bytes);
    free(hit->ref);
    free(hit->v);
    *hit = (series_entry){.bytes = nb, .ref = nr, .len = len, .reflen = reflen, .n = n, .v = nv};
    return hit;
}

static int points_filter(sqlite3_vtab_cursor *cur, int idx_num, const char *idx_str, int argc, sqlite3_value **argv)
{
    (void)idx_str;
    (void)argc;
    points_cursor *c = (points_cursor *)cur;
    points_vtab *t = (points_vtab *)cur->pVtab;
    free(c->v);
    c->v = NULL;
    c->n = 0;
    c->point = 0;
    sqlite3_int64 columns = sqlite3_value_int64(argv[1]);
    c->points = sqlite3_value_type(argv[2]) == SQLITE_NULL ? 0 : sqlite3_value_int64(argv[2]);
    if (sqlite3_value_type(argv[1]) == SQLITE_NULL || columns < 1 || columns > POINTS_MAX_COLUMNS) {
        sqlite3_free(t->base.zErrMsg);
        t->base.zErrMsg = sqlite3_mprintf("pitchlab_points: columns must be 1 to %d", POINTS_MAX_COLUMNS);
        return SQLITE_ERROR;
    }
    c->columns = (size_t)columns;
    if (c->points < 0)
        c->points = 0;
    if (sqlite3_value_type(argv[0]) == SQLITE_NULL)
        return SQLITE_OK; /* rows of NULLs, as pitchlab_series gives for a NULL BLOB */
    const void *b = sqlite3_value_blob(argv[0]);
    size_t len = (size_t)sqlite3_value_bytes(argv[0]);
    size_t n = blob_count(b, len, 8);
    if (n == (size_t)-1 && (n = blob_count(b, len, 4)) == (size_t)-1)
        return SQLITE_OK;
    const void *ref = NULL;
    size_t reflen = 0;
    if (idx_num && blob_is_relative(b, len) && sqlite3_value_type(argv[3]) != SQLITE_NULL) {
        ref = sqlite3_value_blob(argv[3]);
        reflen = (size_t)sqlite3_value_bytes(argv[3]);
    }
    int nomem = 0;
    const series_entry *e = points_lookup(&t->cache, b, len, ref, reflen, n, &nomem);
    if (nomem)
        return SQLITE_NOMEM;
    if (e && n) {
        if (!(c->v = malloc(n * sizeof *c->v)))
            return SQLITE_NOMEM;
        memcpy(c->v, e->v, n * sizeof *c->v);
        c->n = n;
    }
    return SQLITE_OK;
}

static int points_next(sqlite3_vtab_cursor *cur)
{
    ((points_cursor *)cur)->point++;
    return SQLITE_OK;
}

static int points_eof(sqlite3_vtab_cursor *cur)
{
    points_cursor *c = (points_cursor *)cur;
    return c->point >= c->points;
}

static int points_column(sqlite3_vtab_cursor *cur, sqlite3_context *ctx, int col)
{
    points_cursor *c = (points_cursor *)cur;
    if (col == POINTS_POINT) {
        sqlite3_result_int64(ctx, c->point);
    } else if (col >= POINTS_V0 && col < POINTS_V0 + (int)c->columns && c->v) {
        size_t i = (size_t)c->point * c->columns + (size_t)(col - POINTS_V0);
        if (i < c->n && isfinite(c->v[i]))
            sqlite3_result_double(ctx, c->v[i]);
        else
            sqlite3_result_null(ctx);
    } else {
        sqlite3_result_null(ctx); /* a column past `columns`, or the hidden arguments */
    }
    return SQLITE_OK;
}

static int points_rowid(sqlite3_vtab_cursor *cur, sqlite3_int64 *rowid)
{
    *rowid = ((points_cursor *)cur)->point;
    return SQLITE_OK;
}

static const sqlite3_module points_module = {
    .iVersion = 0,
    .xConnect = points_connect,
    .xBestIndex = points_best_index,
    .xDisconnect = points_disconnect,
    .xOpen = points_open,
    .xClose = points_close,
    .xFilter = points_filter,
    .xNext = points_next,
    .xEof = points_eof,
    .xColumn = points_column,
    .xRowid = points_rowid,
};

int blob_sql_register(sqlite3 *db)
{
    int rc = sqlite3_create_function(db, "pitchlab_shard", 2, SQLITE_UTF8 | SQLITE_DETERMINISTIC, NULL, sql_shard,
                                     NULL, NULL);
    series_cache *cache = calloc(1, sizeof *cache);
    if (!cache)
        return SQLITE_NOMEM;
    /* The cache belongs to the 2-argument function (freed with it); the others share it. */
    if (rc == SQLITE_OK)
        rc = sqlite3_create_function_v2(db, "pitchlab_series", 2, SQLITE_UTF8 | SQLITE_DETERMINISTIC, cache,
                                        sql_series, NULL, NULL, series_cache_free);
    else
        free(cache);
    if (rc == SQLITE_OK)
        rc = sqlite3_create_function(db, "pitchlab_series", 1, SQLITE_UTF8 | SQLITE_DETERMINISTIC, cache, sql_series,
                                     NULL, NULL);
    if (rc == SQLITE_OK)
        rc = sqlite3_create_function(db, "pitchlab_series", 3, SQLITE_UTF8 | SQLITE_DETERMINISTIC, cache, sql_series,
                                     NULL, NULL);
    if (rc == SQLITE_OK)
        rc = sqlite3_create_function(db, "pitchlab_resolve", 2, SQLITE_UTF8 | SQLITE_DETERMINISTIC, NULL, sql_resolve,
                                     NULL, NULL);
    if (rc == SQLITE_OK)
        rc = sqlite3_create_function(db, "pitchlab_pack", -1, SQLITE_UTF8, NULL, NULL, sql_pack_step, sql_pack_final);
    if (rc == SQLITE_OK)
        rc = sqlite3_create_module(db, "pitchlab_points", &points_module, NULL);
    return rc;
}
