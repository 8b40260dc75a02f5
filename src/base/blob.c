/* blob.c - the stored layout of per-frame series (blob.h). */
#include "base/blob.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#define BLOB_HEADER 16
#define BLOB_TYPE_F32 1
#define BLOB_TYPE_U8 2
#define BLOB_CODEC_RAW 0
#define BLOB_CODEC_DELTA1 2 /* order-1 difference of the ordered bits, then shuffle + zstd */
#define BLOB_CODEC_DELTA2 3 /* order-2 (linear extrapolation), then shuffle + zstd */
#define BLOB_CODEC_ZSTD 4   /* bytes, zstd alone (type u8) */
#define BLOB_TYPE_QUANT 3
#define BLOB_CODEC_QUANT 5 /* integers on a per-column grid, predicted per column, then shuffle + zstd */
#define BLOB_CODEC_QREF 6  /* the same, as integer differences from a reference series */
/* zstd's level 3 (its default) compresses these series within a few percent of level 19 at
 * a fraction of the time. */
#define BLOB_ZSTD_LEVEL 3
/* The derived series (codecs 5 and 6: kinematics, moments, loads) at level 1: on 1,008
 * trials' kinematics and dynamics BLOBs it compresses in 0.68-0.77 of level 3's CPU time
 * into frames 0.4-0.9 % larger, and decompresses as fast; their predicted, shuffled
 * residuals leave level 3's longer match search little to find.  Markers and analog channels
 * (codecs 2, 3) and bytes (codec 4) stay at level 3. */
#define BLOB_ZSTD_LEVEL_DERIVED 1

/* zstd with small match tables: ZSTD_compress sizes its context for any
 * input (about 1 MB at level 3), which each call allocates and frees; pitchlab's mmap
 * threshold (main.c) turns that into a fresh mapping and its page faults per BLOB, 4.5 times
 * the encoding itself (measured: 1.46 ms per 12,000-value BLOB).  Hash and chain tables of
 * 2^12 entries and a 128 KiB window keep the context small for the series' few kilobytes to
 * a few hundred (0.39 ms; the frames 0.3 % larger).  The frame format is the same. */
/* The last standalone derived BLOBs a context encoded, with the integers and exponents they
 * hold: a series encoded relative to one of them (the Newton-Euler rows against the
 * Lagrangian ones just encoded) takes its integers from here instead of decoding the
 * reference, when the reference's bytes are these bytes (compared in full), so the same
 * integers and the same output. */
#define BLOB_QCACHE 16
#define BLOB_QCACHE_MAX_VALUES (1u << 20) /* larger series (4 MiB of integers) are not kept */
typedef struct qcache_entry {
    unsigned char *bytes;
    size_t len, n, columns;
    uint32_t *q;
    int *e;
} qcache_entry;

struct blob_ctx {
    ZSTD_CCtx *c; /* BLOB_ZSTD_LEVEL, zstd_params set once: ZSTD_compress2 keeps them from frame to frame */
    ZSTD_CCtx *q; /* the same at BLOB_ZSTD_LEVEL_DERIVED */
    ZSTD_DCtx *d;
    qcache_entry qc[BLOB_QCACHE];
    size_t qnext; /* the entry replaced next */
};

static void qcache_clear(qcache_entry *en)
{
    free(en->bytes);
    free(en->q);
    free(en->e);
    memset(en, 0, sizeof *en);
}

/* Keeps a copy of a standalone BLOB just encoded from q and e (nothing when memory runs out:
 * the reference is then decoded, as without the cache). */
static void qcache_put(blob_ctx *cx, const unsigned char *b, size_t len, size_t n, size_t columns, const uint32_t *q,
                       const int *e)
{
    qcache_entry *en = &cx->qc[cx->qnext];
    cx->qnext = (cx->qnext + 1) % BLOB_QCACHE;
    qcache_clear(en);
    en->bytes = malloc(len ? len : 1);
    en->q = malloc((n ? n : 1) * sizeof *en->q);
    en->e = malloc(columns * sizeof *en->e);
    if (!en->bytes || !en->q || !en->e) {
        qcache_clear(en);
        return;
    }
    memcpy(en->bytes, b, len);
    memcpy(en->q, q, n * sizeof *q);
    memcpy(en->e, e, columns * sizeof *e);
    en->len = len;
    en->n = n;
    en->columns = columns;
}

/* The integers and exponents of reference BLOB ref when the context encoded those very bytes. */
static int qcache_get(const blob_ctx *cx, const unsigned char *ref, size_t reflen, size_t n, size_t columns, uint32_t *q,
                      int *e)
{
    for (size_t k = 0; cx && k < BLOB_QCACHE; k++) {
        const qcache_entry *en = &cx->qc[k];
        if (en->bytes && en->len == reflen && en->n == n && en->columns == columns && !memcmp(en->bytes, ref, reflen)) {
            memcpy(q, en->q, n * sizeof *q);
            memcpy(e, en->e, columns * sizeof *e);
            return 1;
        }
    }
    return 0;
}

static size_t zstd_params(ZSTD_CCtx *c, int level)
{
    size_t z = ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, level);
    if (!ZSTD_isError(z))
        z = ZSTD_CCtx_setParameter(c, ZSTD_c_windowLog, 17);
    if (!ZSTD_isError(z))
        z = ZSTD_CCtx_setParameter(c, ZSTD_c_hashLog, 12);
    if (!ZSTD_isError(z))
        z = ZSTD_CCtx_setParameter(c, ZSTD_c_chainLog, 12);
    return z;
}

int blob_ctx_open(blob_ctx **out)
{
    *out = NULL;
    blob_ctx *cx = calloc(1, sizeof *cx);
    if (!cx)
        return BLOB_E_NOMEM;
    cx->c = ZSTD_createCCtx();
    cx->q = ZSTD_createCCtx();
    cx->d = ZSTD_createDCtx();
    if (!cx->c || !cx->q || !cx->d || ZSTD_isError(zstd_params(cx->c, BLOB_ZSTD_LEVEL)) ||
        ZSTD_isError(zstd_params(cx->q, BLOB_ZSTD_LEVEL_DERIVED))) {
        blob_ctx_close(cx);
        return BLOB_E_NOMEM;
    }
    *out = cx;
    return BLOB_OK;
}

void blob_ctx_close(blob_ctx *cx)
{
    if (!cx)
        return;
    ZSTD_freeCCtx(cx->c);
    ZSTD_freeCCtx(cx->q);
    ZSTD_freeDCtx(cx->d);
    for (size_t k = 0; k < BLOB_QCACHE; k++)
        qcache_clear(&cx->qc[k]);
    free(cx);
}

/* One frame with cx's compression context for the level (derived: BLOB_ZSTD_LEVEL_DERIVED,
 * else BLOB_ZSTD_LEVEL), or (cx NULL) a context made for the call. */
static size_t zstd_pack(blob_ctx *cx, int derived, void *dst, size_t cap, const void *src, size_t n)
{
    if (cx)
        return ZSTD_compress2(derived ? cx->q : cx->c, dst, cap, src, n);
    ZSTD_CCtx *c = ZSTD_createCCtx();
    if (!c)
        return (size_t)-1;
    size_t z = zstd_params(c, derived ? BLOB_ZSTD_LEVEL_DERIVED : BLOB_ZSTD_LEVEL);
    if (!ZSTD_isError(z))
        z = ZSTD_compress2(c, dst, cap, src, n);
    ZSTD_freeCCtx(c);
    return z;
}

static size_t zstd_unpack(blob_ctx *cx, void *dst, size_t cap, const void *src, size_t n)
{
    return cx ? ZSTD_decompressDCtx(cx->d, dst, cap, src, n) : ZSTD_decompress(dst, cap, src, n);
}

static const char *const messages[BLOB_STATUS_COUNT] = {
    "ok",
    "out of memory",
    "the BLOB holds another number of values than expected",
    "the BLOB is damaged (its header or compressed data do not decode)",
    "the series is stored as a difference from a reference series that was not given or has changed",
};

const char *blob_strerror(int status)
{
    return status >= 0 && status < BLOB_STATUS_COUNT ? messages[status] : "unknown BLOB error";
}

static void put_u16(unsigned char *p, unsigned v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
}

static void put_u64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static uint64_t get_u64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

static uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint32_t f32_bits(float f)
{
    uint32_t u;
    if (isnan(f))
        f = NAN;
    memcpy(&u, &f, sizeof u);
    return u;
}

static float bits_f32(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* The float32 bits as an unsigned integer that grows with the value (negative values
 * reversed below the positive ones), so nearby values are nearby integers and an integer
 * difference is small where the series is smooth.  ordered_inv undoes it. */
static uint32_t ordered(uint32_t u)
{
    /* u & 0x80000000 ? ~u : u | 0x80000000, without a branch (a series' signs alternate
     * between columns): the mask is all ones for a negative value, the sign bit otherwise. */
    return u ^ (0x80000000u | (0u - (u >> 31)));
}

static uint32_t ordered_inv(uint32_t s)
{
    /* s & 0x80000000 ? s & 0x7fffffff : ~s, without a branch. */
    return s ^ (0x80000000u | ((s >> 31) - 1u));
}

static uint32_t zigzag(uint32_t d)
{
    return d << 1 ^ (uint32_t)-(int32_t)(d >> 31);
}

static uint32_t unzigzag(uint32_t z)
{
    return z >> 1 ^ (uint32_t)-(int32_t)(z & 1);
}

/* The prediction of value i of a column from the same column's earlier frames (wrapping
 * integer arithmetic on the ordered bits; exact to invert). */
static uint32_t predict(const uint32_t *s, size_t i, size_t columns, int order)
{
    if (order >= 2 && i >= 2 * columns)
        return 2u * s[i - columns] - s[i - 2 * columns];
    if (i >= columns)
        return s[i - columns];
    return 0;
}

static int bit_length(uint32_t z)
{
    /* z ? 32 - clz(z) : 0 without the test: 2 z + 1 has one bit more than z, and 1 for 0. */
    return 63 - __builtin_clzll(2 * (uint64_t)z + 1);
}

/* The costs below four values at a time, in GCC's vector extension (SSE2 on x86-64): the
 * same integers as bit_length and zigzag one by one.  bit_length(z) is read off the exponent
 * of z as a float, exact for z < 2^24; a larger z is shifted down by 8 bits first and the 8
 * added back. */
typedef uint32_t blob_v4u __attribute__((vector_size(16)));
typedef int32_t blob_v4i __attribute__((vector_size(16)));
typedef float blob_v4f __attribute__((vector_size(16)));

static inline blob_v4u v4_load(const uint32_t *p)
{
    blob_v4u v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline blob_v4u v4_zigzag(blob_v4u d)
{
    return d << 1 ^ (blob_v4u)((blob_v4i)d >> 31);
}

static inline blob_v4u v4_bit_length(blob_v4u z)
{
    const blob_v4u big = (blob_v4u)((z >> 24) != 0); /* all ones where z >= 2^24 */
    const blob_v4u w = ((z >> 8) & big) | (z & ~big); /* below 2^24 */
    const blob_v4f f = __builtin_convertvector((blob_v4i)w, blob_v4f);
    const blob_v4u e = (blob_v4u)f >> 23;            /* 127 + floor(log2 w), 0 for w = 0 */
    const blob_v4u nz = (blob_v4u)(w != 0);
    return ((e - 126u) & nz) + (8u & big);
}

/* A lane's sums of bit lengths stay below 2^32 over this many steps. */
#define BLOB_V4_BLOCK (1u << 20)

static uint64_t v4_sum(blob_v4u v)
{
    return (uint64_t)v[0] + v[1] + v[2] + v[3];
}

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define BLOB_V4_PLANES 1
typedef unsigned char blob_v16uc __attribute__((vector_size(16)));

/* The 4 x 4 transpose of the bytes of four little-endian words: byte k of word j to byte j of
 * word k (two interleaves of the low and high halves, each its own inverse twice over). */
static inline blob_v4u v4_transpose_bytes(blob_v4u w)
{
    blob_v16uc b = (blob_v16uc)w;
    for (int k = 0; k < 2; k++) {
        /* the high half moved down, then the two halves' bytes interleaved (punpcklbw) */
        const blob_v16uc hi = __builtin_shufflevector(b, b, 8, 9, 10, 11, 12, 13, 14, 15, 8, 9, 10, 11, 12, 13, 14, 15);
        b = __builtin_shufflevector(b, hi, 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    }
    return (blob_v4u)b;
}

/* Bytes 0-3 of the four values z into the planes s0..s3 at [i, i + 4). */
static inline void v4_put_planes(blob_v4u z, unsigned char *s0, unsigned char *s1, unsigned char *s2,
                                 unsigned char *s3, size_t i)
{
    const blob_v4u t = v4_transpose_bytes(z);
    const uint32_t p0 = t[0], p1 = t[1], p2 = t[2], p3 = t[3];
    memcpy(s0 + i, &p0, 4);
    memcpy(s1 + i, &p1, 4);
    memcpy(s2 + i, &p2, 4);
    memcpy(s3 + i, &p3, 4);
}
#endif

static int has_header(const unsigned char *b, size_t len)
{
    return len >= BLOB_HEADER && memcmp(b, "PLS1", 4) == 0;
}

static int decode_quant(blob_ctx *cx, const unsigned char *b, size_t len, const unsigned char *ref, size_t reflen, size_t n,
                        double *out);

/* The shared encoder over ordered bits s[n]. */
static int encode_bits(blob_ctx *cx, const uint32_t *s, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    /* Order 2 wins on smooth series, order 1 on noisy or stepped ones (markers' residuals,
     * camera counts); the residuals' total bit length decides, a cheap stand-in for the
     * compressed size. */
    uint64_t cost[3] = {0, 0, 0};
    size_t i0 = 0;
    for (; i0 < n && i0 < 2 * columns; i0++)
        for (int o = 1; o <= 2; o++)
            cost[o] += (uint64_t)bit_length(zigzag(s[i0] - predict(s, i0, columns, o)));
    /* predict's cases from the third frame on, written out, four values at a time */
    size_t t = i0;
    while (t + 4 <= n) {
        blob_v4u c1 = {0, 0, 0, 0}, c2 = {0, 0, 0, 0};
        for (size_t k = 0; k < BLOB_V4_BLOCK && t + 4 <= n; k++, t += 4) {
            const blob_v4u x = v4_load(s + t), p1 = v4_load(s + t - columns), p2 = v4_load(s + t - 2 * columns);
            c1 += v4_bit_length(v4_zigzag(x - p1));
            c2 += v4_bit_length(v4_zigzag(x - (2u * p1 - p2)));
        }
        cost[1] += v4_sum(c1);
        cost[2] += v4_sum(c2);
    }
    for (; t < n; t++) {
        cost[1] += (uint64_t)bit_length(zigzag(s[t] - s[t - columns]));
        cost[2] += (uint64_t)bit_length(zigzag(s[t] - (2u * s[t - columns] - s[t - 2 * columns])));
    }
    int order = cost[2] < cost[1] ? 2 : 1;
    size_t raw = 4 * n;
    unsigned char *shuffled = malloc(raw ? raw : 1);
    size_t bound = ZSTD_compressBound(raw);
    unsigned char *b = malloc(BLOB_HEADER + bound);
    if (!shuffled || !b) {
        free(shuffled);
        free(b);
        return BLOB_E_NOMEM;
    }
    /* Byte k of every residual together: the high bytes of small residuals are runs of 0.
     * From the third frame on, predict's case for the order written out. */
    unsigned char *s0 = shuffled, *s1 = shuffled + n, *s2 = shuffled + 2 * n, *s3 = shuffled + 3 * n;
    for (size_t i = 0; i < i0; i++) {
        uint32_t z = zigzag(s[i] - predict(s, i, columns, order));
        s0[i] = (unsigned char)z;
        s1[i] = (unsigned char)(z >> 8);
        s2[i] = (unsigned char)(z >> 16);
        s3[i] = (unsigned char)(z >> 24);
    }
    size_t iv = i0;
#ifdef BLOB_V4_PLANES
    /* Four values at a time: their predictions read the input only. */
    for (; iv + 4 <= n; iv += 4) {
        const blob_v4u x = v4_load(s + iv), p1 = v4_load(s + iv - columns);
        const blob_v4u p = order == 2 ? 2u * p1 - v4_load(s + iv - 2 * columns) : p1;
        v4_put_planes(v4_zigzag(x - p), s0, s1, s2, s3, iv);
    }
#endif
    if (order == 2)
        for (size_t i = iv; i < n; i++) {
            uint32_t z = zigzag(s[i] - (2u * s[i - columns] - s[i - 2 * columns]));
            s0[i] = (unsigned char)z;
            s1[i] = (unsigned char)(z >> 8);
            s2[i] = (unsigned char)(z >> 16);
            s3[i] = (unsigned char)(z >> 24);
        }
    else
        for (size_t i = iv; i < n; i++) {
            uint32_t z = zigzag(s[i] - s[i - columns]);
            s0[i] = (unsigned char)z;
            s1[i] = (unsigned char)(z >> 8);
            s2[i] = (unsigned char)(z >> 16);
            s3[i] = (unsigned char)(z >> 24);
        }
    memcpy(b, "PLS1", 4);
    b[4] = BLOB_TYPE_F32;
    b[5] = order == 2 ? BLOB_CODEC_DELTA2 : BLOB_CODEC_DELTA1;
    put_u16(b + 6, (unsigned)columns);
    put_u64(b + 8, n);
    size_t z = zstd_pack(cx, 0, b + BLOB_HEADER, bound, shuffled, raw);
    free(shuffled);
    if (ZSTD_isError(z)) {
        free(b);
        return BLOB_E_NOMEM;
    }
    *out = b;
    *len = BLOB_HEADER + z;
    return BLOB_OK;
}

int blob_encode_f32_cx(blob_ctx *cx, const float *v, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    if (columns == 0 || columns > 65535)
        columns = 1;
    uint32_t *s = malloc((n ? n : 1) * sizeof *s);
    if (!s)
        return BLOB_E_NOMEM;
    /* ordered(f32_bits(v[i])), four at a time: a NaN (exponent all ones, fraction not 0)
     * becomes the quiet NaN's bits, then the sign decides the mask. */
    const uint32_t qnan = f32_bits(NAN);
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        blob_v4u u;
        memcpy(&u, v + i, sizeof u);
        const blob_v4u nan = (blob_v4u)((u & 0x7fffffffu) > 0x7f800000u);
        u = (u & ~nan) | (qnan & nan);
        u ^= 0x80000000u | (0u - (u >> 31));
        memcpy(s + i, &u, sizeof u);
    }
    for (; i < n; i++)
        s[i] = ordered(f32_bits(v[i]));
    int rc = encode_bits(cx, s, n, columns, out, len);
    free(s);
    return rc;
}

size_t blob_count(const void *blob, size_t len, size_t bytes_per_legacy_value)
{
    const unsigned char *b = blob;
    if (b && has_header(b, len)) {
        uint64_t n = get_u64(b + 8);
        return n > SIZE_MAX / 8 ? (size_t)-1 : (size_t)n;
    }
    if (bytes_per_legacy_value == 0 || len % bytes_per_legacy_value)
        return (size_t)-1;
    return len / bytes_per_legacy_value;
}

/* The ordered bits bits[n] from the shuffled residuals of a codec 2 or 3 BLOB; with f32, the
 * floats as well, written in the same pass (inlined twice, so the test on f32 is made once). */
static inline __attribute__((always_inline)) void unpredict_bits(const unsigned char *shuffled, size_t n, size_t columns,
                                                                 int order, uint32_t *bits, float *f32)
{
    const unsigned char *s0 = shuffled, *s1 = shuffled + n, *s2 = shuffled + 2 * n, *s3 = shuffled + 3 * n;
#define BLOB_RESIDUAL(i) unzigzag((uint32_t)s0[i] | (uint32_t)s1[i] << 8 | (uint32_t)s2[i] << 16 | (uint32_t)s3[i] << 24)
    size_t i = 0;
    for (; i < n && i < 2 * columns; i++) {
        bits[i] = BLOB_RESIDUAL(i) + predict(bits, i, columns, order);
        if (f32)
            f32[i] = bits_f32(ordered_inv(bits[i]));
    }
    /* From the third frame on, predict's two cases written out; with four columns or more,
     * four values at a time (each lane's prediction reads values at least four back, all
     * restored already; the same wrapping integer arithmetic). */
#ifdef BLOB_V4_PLANES
    if (columns >= 4)
        for (; i + 4 <= n; i += 4) {
            /* The four values' bytes, a word from each plane, transposed into the values. */
            uint32_t wa, wb, wc, wd;
            memcpy(&wa, s0 + i, 4);
            memcpy(&wb, s1 + i, 4);
            memcpy(&wc, s2 + i, 4);
            memcpy(&wd, s3 + i, 4);
            const blob_v4u z = v4_transpose_bytes((blob_v4u){wa, wb, wc, wd});
            const blob_v4u p1 = v4_load(bits + i - columns);
            const blob_v4u pred = order == 2 ? 2u * p1 - v4_load(bits + i - 2 * columns) : p1;
            const blob_v4u v = (z >> 1 ^ (0u - (z & 1u))) + pred;
            memcpy(bits + i, &v, sizeof v);
            if (f32) {
                const blob_v4u plain = v ^ (0x80000000u | ((v >> 31) - 1u));
                memcpy(f32 + i, &plain, sizeof plain);
            }
        }
#endif
    if (order == 2)
        for (; i < n; i++) {
            uint32_t v = BLOB_RESIDUAL(i) + (2u * bits[i - columns] - bits[i - 2 * columns]);
            bits[i] = v;
            if (f32)
                f32[i] = bits_f32(ordered_inv(v));
        }
    else
        for (; i < n; i++) {
            uint32_t v = BLOB_RESIDUAL(i) + bits[i - columns];
            bits[i] = v;
            if (f32)
                f32[i] = bits_f32(ordered_inv(v));
        }
#undef BLOB_RESIDUAL
}

/* Decodes into float32 bits (bits[n]), or with f32 into the floats f32[n] (bits[n] then
 * its work space); legacy float64 BLOBs are not handled here. */
static int decode_bits(blob_ctx *cx, const unsigned char *b, size_t len, size_t n, uint32_t *bits, float *f32)
{
    if (get_u64(b + 8) != n)
        return BLOB_E_SIZE;
    if (b[4] != BLOB_TYPE_F32)
        return BLOB_E_CORRUPT;
    size_t columns = (size_t)b[6] | (size_t)b[7] << 8;
    if (columns == 0)
        return BLOB_E_CORRUPT;
    const unsigned char *payload = b + BLOB_HEADER;
    size_t plen = len - BLOB_HEADER, raw = 4 * n;
    int codec = b[5];
    if (codec == BLOB_CODEC_RAW) {
        if (plen != raw)
            return BLOB_E_CORRUPT;
        for (size_t i = 0; i < n; i++)
            bits[i] = get_u32(payload + 4 * i);
        for (size_t i = 0; f32 && i < n; i++)
            f32[i] = bits_f32(bits[i]);
        return BLOB_OK;
    }
    if (codec != BLOB_CODEC_DELTA1 && codec != BLOB_CODEC_DELTA2)
        return BLOB_E_CORRUPT;
    unsigned long long declared = ZSTD_getFrameContentSize(payload, plen);
    if (declared != raw)
        return BLOB_E_CORRUPT;
    unsigned char *shuffled = malloc(raw);
    if (!shuffled)
        return BLOB_E_NOMEM;
    size_t got = zstd_unpack(cx, shuffled, raw, payload, plen);
    if (ZSTD_isError(got) || got != raw) {
        free(shuffled);
        return BLOB_E_CORRUPT;
    }
    /* Undo the shuffle, then the predictor, frame by frame: the values a prediction needs
     * are restored before it. */
    const int order = codec == BLOB_CODEC_DELTA2 ? 2 : 1;
    if (f32)
        unpredict_bits(shuffled, n, columns, order, bits, f32);
    else {
        unpredict_bits(shuffled, n, columns, order, bits, NULL);
        for (size_t i = 0; i < n; i++)
            bits[i] = ordered_inv(bits[i]);
    }
    free(shuffled);
    return BLOB_OK;
}

int blob_decode_cx(blob_ctx *cx, const void *blob, size_t len, size_t n, double *out)
{
    const unsigned char *b = blob;
    if (n == 0)
        return len == 0 || (b && has_header(b, len) && get_u64(b + 8) == 0) ? BLOB_OK : BLOB_E_SIZE;
    if (!b)
        return BLOB_E_SIZE;
    if (!has_header(b, len)) {
        if (len == 8 * n) {
            for (size_t i = 0; i < n; i++) {
                uint64_t u = get_u64(b + 8 * i);
                double d;
                memcpy(&d, &u, sizeof d);
                out[i] = d;
            }
            return BLOB_OK;
        }
        if (len == 4 * n) {
            for (size_t i = 0; i < n; i++)
                out[i] = (double)bits_f32(get_u32(b + 4 * i));
            return BLOB_OK;
        }
        return BLOB_E_SIZE;
    }
    if (b[4] == BLOB_TYPE_QUANT)
        return decode_quant(cx, b, len, NULL, 0, n, out);
    uint32_t *bits = malloc(n * sizeof *bits);
    if (!bits)
        return BLOB_E_NOMEM;
    int rc = decode_bits(cx, b, len, n, bits, NULL);
    if (rc == BLOB_OK)
        for (size_t i = 0; i < n; i++)
            out[i] = (double)bits_f32(bits[i]);
    free(bits);
    return rc;
}

int blob_decode_f32_cx(blob_ctx *cx, const void *blob, size_t len, size_t n, float *out)
{
    const unsigned char *b = blob;
    if (n == 0)
        return len == 0 || (b && has_header(b, len) && get_u64(b + 8) == 0) ? BLOB_OK : BLOB_E_SIZE;
    if (!b)
        return BLOB_E_SIZE;
    if (!has_header(b, len)) {
        if (len == 4 * n) {
            for (size_t i = 0; i < n; i++)
                out[i] = bits_f32(get_u32(b + 4 * i));
            return BLOB_OK;
        }
        if (len == 8 * n) {
            for (size_t i = 0; i < n; i++) {
                uint64_t u = get_u64(b + 8 * i);
                double d;
                memcpy(&d, &u, sizeof d);
                out[i] = (float)d;
            }
            return BLOB_OK;
        }
        return BLOB_E_SIZE;
    }
    if (b[4] == BLOB_TYPE_QUANT) {
        double *d = malloc(n * sizeof *d);
        int rc = d ? decode_quant(cx, b, len, NULL, 0, n, d) : BLOB_E_NOMEM;
        if (rc == BLOB_OK)
            for (size_t i = 0; i < n; i++)
                out[i] = (float)d[i];
        free(d);
        return rc;
    }
    uint32_t *bits = malloc(n * sizeof *bits);
    if (!bits)
        return BLOB_E_NOMEM;
    int rc = decode_bits(cx, b, len, n, bits, out);
    free(bits);
    return rc;
}

int blob_encode_u8_cx(blob_ctx *cx, const unsigned char *v, size_t n, unsigned char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    size_t bound = ZSTD_compressBound(n);
    unsigned char *b = malloc(BLOB_HEADER + bound);
    if (!b)
        return BLOB_E_NOMEM;
    memcpy(b, "PLS1", 4);
    b[4] = BLOB_TYPE_U8;
    b[5] = BLOB_CODEC_ZSTD;
    put_u16(b + 6, 1);
    put_u64(b + 8, n);
    size_t z = zstd_pack(cx, 0, b + BLOB_HEADER, bound, v, n);
    if (ZSTD_isError(z)) {
        free(b);
        return BLOB_E_NOMEM;
    }
    *out = b;
    *len = BLOB_HEADER + z;
    return BLOB_OK;
}

int blob_decode_u8_cx(blob_ctx *cx, const void *blob, size_t len, size_t n, unsigned char *out)
{
    const unsigned char *b = blob;
    if (!b || !has_header(b, len)) {
        if (len != n)
            return BLOB_E_SIZE;
        if (n)
            memcpy(out, b, n);
        return BLOB_OK;
    }
    if (get_u64(b + 8) != n)
        return BLOB_E_SIZE;
    if (b[4] != BLOB_TYPE_U8 || b[5] != BLOB_CODEC_ZSTD)
        return BLOB_E_CORRUPT;
    if (n == 0)
        return len == BLOB_HEADER || ZSTD_getFrameContentSize(b + BLOB_HEADER, len - BLOB_HEADER) == 0 ? BLOB_OK
                                                                                                      : BLOB_E_CORRUPT;
    if (ZSTD_getFrameContentSize(b + BLOB_HEADER, len - BLOB_HEADER) != n)
        return BLOB_E_CORRUPT;
    size_t got = zstd_unpack(cx, out, n, b + BLOB_HEADER, len - BLOB_HEADER);
    return ZSTD_isError(got) || got != n ? BLOB_E_CORRUPT : BLOB_OK;
}

/* ---- derived series: integers on a per-column grid (codecs 5 and 6) ------------------------- */

/* Value = q x 2^e: e per column from the column's largest magnitude M, so that the step 2^e
 * lies in (M 2^-17, M 2^-16] and |q| < 2^17; a missing value is QUANT_NAN. */
#define QUANT_BITS 16
#define QUANT_NAN 0x80000000u
/* A difference from a reference keeps the reference's grid while |q| stays below this. */
#define QUANT_REF_LIMIT 1073741824.0
#define QUANT_COL_BYTES 3 /* per column: i16 exponent, u8 prediction order */

static uint64_t fnv1a64(const unsigned char *b, size_t len)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < len; i++)
        h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

static int column_exponent(const double *v, size_t rows, size_t columns, size_t c)
{
    double m = 0;
    for (size_t r = 0; r < rows; r++) {
        double x = v[r * columns + c];
        if (isfinite(x) && fabs(x) > m)
            m = fabs(x);
    }
    if (!(m > 0))
        return 0;
    int ex;
    (void)frexp(m, &ex); /* m = f 2^ex, f in [0.5, 1): floor(log2 m) = ex - 1 */
    return ex - 1 - QUANT_BITS;
}

/* The value predicted for row r of one column from its earlier rows h[] (a missing value
 * counts as 0 there): the polynomial through the previous `order` (0-3) values, in wrapping
 * integer arithmetic, exact to invert.  (A linear predictor fitted per column, as FLAC's,
 * was measured too: 5 % smaller loads at 2.5 times the encoding time.) */
static uint32_t qpredict(const int32_t *h, size_t r, int order)
{
    if (order > (int)r)
        order = (int)r;
    switch (order) {
    case 1:
        return (uint32_t)h[r - 1];
    case 2:
        return 2u * (uint32_t)h[r - 1] - (uint32_t)h[r - 2];
    case 3:
        return 3u * (uint32_t)h[r - 1] - 3u * (uint32_t)h[r - 2] + (uint32_t)h[r - 3];
    default:
        return 0;
    }
}

/* qpredict in the encoder's and decoder's row loops: from row 3 on every order has its rows,
 * so the cases are written out without qpredict's clamp and switch (the same wrapping
 * arithmetic, the same values). */
static inline uint32_t qpredict_rows(const int32_t *h, size_t r, int o)
{
    if (r < 3)
        return qpredict(h, r, o);
    if (o == 0)
        return 0;
    if (o == 1)
        return (uint32_t)h[r - 1];
    if (o == 2)
        return 2u * (uint32_t)h[r - 1] - (uint32_t)h[r - 2];
    return 3u * (uint32_t)h[r - 1] - 3u * (uint32_t)h[r - 2] + (uint32_t)h[r - 3];
}

static int32_t history(uint32_t q)
{
    return q == QUANT_NAN ? 0 : (int32_t)q;
}

/* Encodes integers q[n] (row-major, n = rows x columns) with exponents e[columns] as codec
 * 5, or as codec 6 (then q holds the differences from the reference, whose hash is given).
 * Per column: i16 exponent, u8 prediction order. */
static int encode_ints(blob_ctx *cx, const uint32_t *q, size_t n, size_t columns, const int *e, int codec, uint64_t hash,
                       unsigned char **out, size_t *len)
{
    size_t rows = n / columns, raw = 4 * n;
    unsigned char *orders = calloc(columns, 1);
    uint32_t *cols = malloc((n ? n : 1) * sizeof *cols);
    int32_t *hist = malloc((n ? n : 1) * sizeof *hist); /* every column's history, column-major */
    if (!orders || !cols || !hist) {
        free(orders);
        free(cols);
        free(hist);
        return BLOB_E_NOMEM;
    }
    size_t head = BLOB_HEADER + (codec == BLOB_CODEC_QREF ? 8 : 0);
    for (size_t c = 0; c < columns; c++) {
        uint32_t *col = cols + c * rows;
        int32_t *h = hist + c * rows;
        for (size_t r = 0; r < rows; r++) {
            col[r] = q[r * columns + c];
            h[r] = history(col[r]);
        }
        /* The order whose residuals are shortest in bits (a stand-in for the compressed
         * size): 2-3 for smooth angles, 1 or 0 for noisy series and differences.  From row
         * 3 on, the four predictions of qpredict written out (the same wrapping arithmetic). */
        uint64_t cost[4] = {0};
        for (size_t r = 0; r < rows && r < 3; r++)
            for (int o = 0; o <= 3; o++)
                cost[o] += (uint64_t)bit_length(zigzag(col[r] - qpredict(h, r, o)));
        size_t r = 3;
        const uint32_t *hu = (const uint32_t *)h; /* the histories as unsigned, for the wrapping sums */
        while (r + 4 <= rows) {
            blob_v4u c0 = {0, 0, 0, 0}, c1 = c0, c2 = c0, c3 = c0;
            for (size_t k = 0; k < BLOB_V4_BLOCK && r + 4 <= rows; k++, r += 4) {
                const blob_v4u x = v4_load(col + r), h1 = v4_load(hu + r - 1), h2 = v4_load(hu + r - 2),
                               h3 = v4_load(hu + r - 3);
                c0 += v4_bit_length(v4_zigzag(x));
                c1 += v4_bit_length(v4_zigzag(x - h1));
                c2 += v4_bit_length(v4_zigzag(x - (2u * h1 - h2)));
                c3 += v4_bit_length(v4_zigzag(x - (3u * h1 - 3u * h2 + h3)));
            }
            cost[0] += v4_sum(c0);
            cost[1] += v4_sum(c1);
            cost[2] += v4_sum(c2);
            cost[3] += v4_sum(c3);
        }
        for (; r < rows; r++) {
            const uint32_t x = col[r], h1 = (uint32_t)h[r - 1], h2 = (uint32_t)h[r - 2], h3 = (uint32_t)h[r - 3];
            cost[0] += (uint64_t)bit_length(zigzag(x));
            cost[1] += (uint64_t)bit_length(zigzag(x - h1));
            cost[2] += (uint64_t)bit_length(zigzag(x - (2u * h1 - h2)));
            cost[3] += (uint64_t)bit_length(zigzag(x - (3u * h1 - 3u * h2 + h3)));
        }
        int best = 0;
        for (int o = 1; o <= 3; o++)
            if (cost[o] < cost[best])
                best = o;
        orders[c] = (unsigned char)best;
        head += QUANT_COL_BYTES;
    }
    size_t bound = ZSTD_compressBound(raw);
    unsigned char *b = malloc(head + bound);
    unsigned char *shuffled = malloc(raw ? raw : 1);
    if (!b || !shuffled) {
        free(b);
        free(shuffled);
        free(orders);
        free(cols);
        free(hist);
        return BLOB_E_NOMEM;
    }
    memcpy(b, "PLS1", 4);
    b[4] = BLOB_TYPE_QUANT;
    b[5] = (unsigned char)codec;
    put_u16(b + 6, (unsigned)columns);
    put_u64(b + 8, n);
    unsigned char *w = b + BLOB_HEADER;
    for (size_t c = 0; c < columns; c++) {
        put_u16(w, (unsigned)(uint16_t)(int16_t)e[c]);
        w[2] = orders[c];
        w += QUANT_COL_BYTES;
        /* Column-major residuals, byte k of every residual together: the high bytes of
         * small residuals are runs of 0. */
        const uint32_t *col = cols + c * rows;
        const int32_t *h = hist + c * rows;
        const int o = orders[c];
        unsigned char *s0 = shuffled + c * rows, *s1 = s0 + n, *s2 = s1 + n, *s3 = s2 + n;
        /* The first rows by qpredict, the rest with the order's case written out (the
         * histories computed once, for the costs above). */
#define BLOB_PUT_RESIDUAL(pred)                                                                    \
    do {                                                                                           \
        uint32_t z_ = zigzag(col[r] - (pred));                                                     \
        s0[r] = (unsigned char)z_;                                                                 \
        s1[r] = (unsigned char)(z_ >> 8);                                                          \
        s2[r] = (unsigned char)(z_ >> 16);                                                         \
        s3[r] = (unsigned char)(z_ >> 24);                                                         \
    } while (0)
        size_t r = 0;
        for (; r < rows && r < 3; r++)
            BLOB_PUT_RESIDUAL(qpredict(h, r, o));
#ifdef BLOB_V4_PLANES
        /* Four rows at a time (the integers and histories are all known). */
        const uint32_t *hu = (const uint32_t *)h;
        for (; r + 4 <= rows; r += 4) {
            const blob_v4u x = v4_load(col + r);
            blob_v4u p = {0, 0, 0, 0};
            if (o == 1)
                p = v4_load(hu + r - 1);
            else if (o == 2)
                p = 2u * v4_load(hu + r - 1) - v4_load(hu + r - 2);
            else if (o == 3)
                p = 3u * v4_load(hu + r - 1) - 3u * v4_load(hu + r - 2) + v4_load(hu + r - 3);
            v4_put_planes(v4_zigzag(x - p), s0, s1, s2, s3, r);
        }
#endif
        if (o == 0)
            for (; r < rows; r++)
                BLOB_PUT_RESIDUAL(0u);
        else if (o == 1)
            for (; r < rows; r++)
                BLOB_PUT_RESIDUAL((uint32_t)h[r - 1]);
        else if (o == 2)
            for (; r < rows; r++)
                BLOB_PUT_RESIDUAL(2u * (uint32_t)h[r - 1] - (uint32_t)h[r - 2]);
        else
            for (; r < rows; r++)
                BLOB_PUT_RESIDUAL(3u * (uint32_t)h[r - 1] - 3u * (uint32_t)h[r - 2] + (uint32_t)h[r - 3]);
#undef BLOB_PUT_RESIDUAL
    }
    if (codec == BLOB_CODEC_QREF)
        put_u64(w, hash);
    size_t z = zstd_pack(cx, 1, b + head, bound, shuffled, raw);
    free(shuffled);
    free(orders);
    free(cols);
    free(hist);
    if (ZSTD_isError(z)) {
        free(b);
        return BLOB_E_NOMEM;
    }
    *out = b;
    *len = head + z;
    return BLOB_OK;
}

/* Decodes a codec 5 or 6 BLOB into integers q[n] and exponents e[columns]; for codec 6 the
 * differences are added to the reference's integers (ref, reflen: a codec 5 BLOB whose bytes
 * hash to the stored hash). */
static int decode_ints(blob_ctx *cx, const unsigned char *b, size_t len, size_t n, const unsigned char *ref, size_t reflen,
                       uint32_t *q, int *e)
{
    size_t columns = (size_t)b[6] | (size_t)b[7] << 8;
    int codec = b[5];
    if (b[4] != BLOB_TYPE_QUANT || (codec != BLOB_CODEC_QUANT && codec != BLOB_CODEC_QREF) || columns == 0 ||
        n % columns)
        return BLOB_E_CORRUPT;
    size_t rows = n / columns, raw = 4 * n;
    unsigned char *orders = malloc(columns);
    if (!orders)
        return BLOB_E_NOMEM;
    /* The column headers, each checked before it is read. */
    size_t at = BLOB_HEADER;
    for (size_t c = 0; c < columns; c++) {
        if (len < at + QUANT_COL_BYTES) {
            free(orders);
            return BLOB_E_CORRUPT;
        }
        e[c] = (int16_t)(uint16_t)(b[at] | b[at + 1] << 8);
        orders[c] = b[at + 2];
        at += QUANT_COL_BYTES;
        if (e[c] < -1200 || e[c] > 1100 || orders[c] > 3) {
            free(orders);
            return BLOB_E_CORRUPT;
        }
    }
    if (codec == BLOB_CODEC_QREF) {
        if (len < at + 8) {
            free(orders);
            return BLOB_E_CORRUPT;
        }
        if (!ref || !has_header(ref, reflen) || ref[4] != BLOB_TYPE_QUANT || ref[5] != BLOB_CODEC_QUANT ||
            get_u64(ref + 8) != n || memcmp(ref + 6, b + 6, 2) || fnv1a64(ref, reflen) != get_u64(b + at)) {
            free(orders);
            return BLOB_E_REF;
        }
        int *er = malloc(columns * sizeof *er);
        int rc = er ? decode_ints(cx, ref, reflen, n, NULL, 0, q, er) : BLOB_E_NOMEM;
        free(er);
        if (rc) {
            free(orders);
            return rc == BLOB_E_NOMEM ? rc : BLOB_E_REF;
        }
        at += 8;
    }
    unsigned char *shuffled = NULL;
    int32_t *h = NULL;
    int rc = BLOB_OK;
    if (ZSTD_getFrameContentSize(b + at, len - at) != raw)
        rc = BLOB_E_CORRUPT;
    else if (!(shuffled = malloc(raw ? raw : 1)) || !(h = malloc((rows ? rows : 1) * sizeof *h)))
        rc = BLOB_E_NOMEM;
    else {
        size_t got = zstd_unpack(cx, shuffled, raw, b + at, len - at);
        if (ZSTD_isError(got) || got != raw)
            rc = BLOB_E_CORRUPT;
    }
    for (size_t c = 0; c < columns && rc == BLOB_OK; c++) {
        const unsigned char *s0 = shuffled + c * rows, *s1 = s0 + n, *s2 = s1 + n, *s3 = s2 + n;
        const int o = orders[c];
        for (size_t r = 0; r < rows; r++) {
            uint32_t z = (uint32_t)s0[r] | (uint32_t)s1[r] << 8 | (uint32_t)s2[r] << 16 | (uint32_t)s3[r] << 24;
            uint32_t p = qpredict_rows(h, r, o);
            uint32_t v = unzigzag(z) + p;
            h[r] = history(v);
            if (codec == BLOB_CODEC_QREF)
                q[r * columns + c] += v;
            else
                q[r * columns + c] = v;
        }
    }
    free(shuffled);
    free(h);
    free(orders);
    return rc;
}

/* Value = q x 2^e: a multiplication by the power of two, exact while the result is normal,
 * or ldexp for the exponents whose 2^e is not itself a normal double. */
static void ints_to_doubles(const uint32_t *q, size_t n, size_t columns, const int *e, double *out)
{
    size_t rows = n / columns;
    for (size_t c = 0; c < columns; c++) {
        int exact = e[c] >= -1000 && e[c] <= 1000;
        double f = exact ? ldexp(1.0, e[c]) : 0;
        for (size_t r = 0; r < rows; r++) {
            size_t i = r * columns + c;
            out[i] = q[i] == QUANT_NAN ? NAN : exact ? (double)(int32_t)q[i] * f : ldexp((double)(int32_t)q[i], e[c]);
        }
    }
}

/* nearbyint(y) in the default rounding mode (to nearest, ties to even) without the call:
 * for |y| < 2^51, 1.5 2^52 + y lies where the doubles are the integers, so the sum is y
 * rounded (1.5 2^52 is even, so a tie goes to y's even neighbour) and the difference is
 * exact.  Only the sign of a zero can differ, which the integer it becomes does not keep. */
static double round_even(double y)
{
    const double big = 0x1.8p52;
    return fabs(y) < 0x1p51 ? (y + big) - big : nearbyint(y);
}

/* Quantizes v on the grids e (NULL: each column's own); 0 when a value does not fit.
 * x 2^-e is a multiplication by the power of two when that is a normal double (the product
 * rounded once, as ldexp rounds it), ldexp otherwise. */
static int quantize(const double *v, size_t n, size_t columns, int *e, int given, uint32_t *q)
{
    size_t rows = n / columns;
    if (!given)
        for (size_t c = 0; c < columns; c++)
            e[c] = column_exponent(v, rows, columns, c);
    for (size_t c = 0; c < columns; c++) {
        const int exact = e[c] >= -1000 && e[c] <= 1000;
        const double f = exact ? ldexp(1.0, -e[c]) : 0;
        for (size_t i = c; i < n; i += columns) {
            double x = v[i];
            if (!isfinite(x)) {
                q[i] = QUANT_NAN;
                continue;
            }
            double s = round_even(exact ? x * f : ldexp(x, -e[c]));
            if (!(fabs(s) < QUANT_REF_LIMIT))
                return 0;
            q[i] = (uint32_t)(int32_t)s;
        }
    }
    return 1;
}

static int encode_quant(blob_ctx *cx, const double *v, size_t n, size_t columns, const unsigned char *ref, size_t reflen,
                        unsigned char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    if (columns == 0 || columns > 65535 || n % columns)
        columns = 1;
    uint32_t *q = malloc((n ? n : 1) * sizeof *q);
    uint32_t *qr = NULL;
    int *e = malloc(columns * sizeof *e), *er = NULL;
    if (!q || !e) {
        free(q);
        free(e);
        return BLOB_E_NOMEM;
    }
    int rc = BLOB_OK;
    if (ref && has_header(ref, reflen) && ref[4] == BLOB_TYPE_QUANT && ref[5] == BLOB_CODEC_QUANT &&
        get_u64(ref + 8) == n && ((size_t)ref[6] | (size_t)ref[7] << 8) == columns && n) {
        qr = malloc(n * sizeof *qr);
        er = malloc(columns * sizeof *er);
        if (!qr || !er) {
            rc = BLOB_E_NOMEM;
        } else if (qcache_get(cx, ref, reflen, n, columns, qr, er) || decode_ints(cx, ref, reflen, n, NULL, 0, qr, er) == BLOB_OK) {
            /* The reference's grid serves when it is at least as fine as the series' own. */
            int fine = 1;
            for (size_t c = 0; c < columns && fine; c++)
                fine = er[c] <= column_exponent(v, n / columns, columns, c);
            if (fine && quantize(v, n, columns, er, 1, q)) {
                for (size_t i = 0; i < n; i++)
                    q[i] -= qr[i];
                rc = encode_ints(cx, q, n, columns, er, BLOB_CODEC_QREF, fnv1a64(ref, reflen), out, len);
                free(q);
                free(qr);
                free(e);
                free(er);
                return rc;
            }
        }
    }
    free(qr);
    free(er);
    if (rc == BLOB_OK) {
        quantize(v, n, columns, e, 0, q);
        rc = encode_ints(cx, q, n, columns, e, BLOB_CODEC_QUANT, 0, out, len);
        if (rc == BLOB_OK && cx && n <= BLOB_QCACHE_MAX_VALUES)
            qcache_put(cx, *out, *len, n, columns, q, e);
    }
    free(q);
    free(e);
    return rc;
}

int blob_encode_cx(blob_ctx *cx, const double *v, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    return encode_quant(cx, v, n, columns, NULL, 0, out, len);
}

int blob_encode_ref_cx(blob_ctx *cx, const double *v, size_t n, size_t columns, const void *ref, size_t reflen, unsigned char **out,
                    size_t *len)
{
    return encode_quant(cx, v, n, columns, ref, reflen, out, len);
}

int blob_is_relative(const void *blob, size_t len)
{
    const unsigned char *b = blob;
    return b && has_header(b, len) && b[4] == BLOB_TYPE_QUANT && b[5] == BLOB_CODEC_QREF;
}

/* Decodes a quantized BLOB of n values (ref for codec 6) into doubles. */
static int decode_quant(blob_ctx *cx, const unsigned char *b, size_t len, const unsigned char *ref, size_t reflen, size_t n,
                        double *out)
{
    if (get_u64(b + 8) != n)
        return BLOB_E_SIZE;
    size_t columns = (size_t)b[6] | (size_t)b[7] << 8;
    if (columns == 0)
        return BLOB_E_CORRUPT;
    uint32_t *q = malloc(n * sizeof *q);
    int *e = malloc(columns * sizeof *e);
    int rc = q && e ? decode_ints(cx, b, len, n, ref, reflen, q, e) : BLOB_E_NOMEM;
    if (rc == BLOB_OK)
        ints_to_doubles(q, n, columns, e, out);
    free(q);
    free(e);
    return rc;
}

int blob_decode_ref_cx(blob_ctx *cx, const void *blob, size_t len, const void *ref, size_t reflen, size_t n, double *out)
{
    const unsigned char *b = blob;
    if (n && b && has_header(b, len) && b[4] == BLOB_TYPE_QUANT)
        return decode_quant(cx, b, len, ref, reflen, n, out);
    return blob_decode_cx(cx, blob, len, n, out);
}

int blob_resolve_cx(blob_ctx *cx, const void *blob, size_t len, const void *ref, size_t reflen, unsigned char **out, size_t *outlen)
{
    *out = NULL;
    *outlen = 0;
    const unsigned char *b = blob;
    if (!blob_is_relative(b, len))
        return BLOB_E_CORRUPT;
    size_t n = (size_t)get_u64(b + 8), columns = (size_t)b[6] | (size_t)b[7] << 8;
    if (columns == 0 || n % columns || n > SIZE_MAX / 8)
        return BLOB_E_CORRUPT;
    uint32_t *q = malloc((n ? n : 1) * sizeof *q);
    int *e = malloc(columns * sizeof *e);
    int rc = q && e ? decode_ints(cx, b, len, n, ref, reflen, q, e) : BLOB_E_NOMEM;
    if (rc == BLOB_OK)
        rc = encode_ints(cx, q, n, columns, e, BLOB_CODEC_QUANT, 0, out, outlen);
    free(q);
    free(e);
    return rc;
}

/* The entry points without a context: each call makes its own (the same bytes). */
int blob_encode(const double *v, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    return blob_encode_cx(NULL, v, n, columns, out, len);
}

int blob_encode_ref(const double *v, size_t n, size_t columns, const void *ref, size_t reflen, unsigned char **out,
                    size_t *len)
{
    return blob_encode_ref_cx(NULL, v, n, columns, ref, reflen, out, len);
}

int blob_decode_ref(const void *blob, size_t len, const void *ref, size_t reflen, size_t n, double *out)
{
    return blob_decode_ref_cx(NULL, blob, len, ref, reflen, n, out);
}

int blob_resolve(const void *blob, size_t len, const void *ref, size_t reflen, unsigned char **out, size_t *outlen)
{
    return blob_resolve_cx(NULL, blob, len, ref, reflen, out, outlen);
}

int blob_decode(const void *blob, size_t len, size_t n, double *out)
{
    return blob_decode_cx(NULL, blob, len, n, out);
}

int blob_encode_f32(const float *v, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    return blob_encode_f32_cx(NULL, v, n, columns, out, len);
}

int blob_decode_f32(const void *blob, size_t len, size_t n, float *out)
{
    return blob_decode_f32_cx(NULL, blob, len, n, out);
}

int blob_encode_u8(const unsigned char *v, size_t n, unsigned char **out, size_t *len)
{
    return blob_encode_u8_cx(NULL, v, n, out, len);
}

int blob_decode_u8(const void *blob, size_t len, size_t n, unsigned char *out)
{
    return blob_decode_u8_cx(NULL, blob, len, n, out);
}
