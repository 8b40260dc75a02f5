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
    return rc;
}
