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
/* zstd's level 3 (its default) compresses these series within a few percent of level 19 at
 * a fraction of the time. */
#define BLOB_ZSTD_LEVEL 3

static const char *const messages[BLOB_STATUS_COUNT] = {
    "ok",
    "out of memory",
    "the BLOB holds another number of values than expected",
    "the BLOB is damaged (its header or compressed data do not decode)",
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
    return u & 0x80000000u ? ~u : u | 0x80000000u;
}

static uint32_t ordered_inv(uint32_t s)
{
    return s & 0x80000000u ? s & 0x7fffffffu : ~s;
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
    return z ? 32 - __builtin_clz(z) : 0;
}

static int has_header(const unsigned char *b, size_t len)
{
    return len >= BLOB_HEADER && memcmp(b, "PLS1", 4) == 0;
}

/* The shared encoder over ordered bits s[n]. */
static int encode_bits(const uint32_t *s, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    /* Order 2 wins on smooth series, order 1 on noisy or stepped ones (markers' residuals,
     * camera counts); the residuals' total bit length decides, a cheap stand-in for the
     * compressed size. */
    uint64_t cost[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int o = 1; o <= 2; o++)
            cost[o] += (uint64_t)bit_length(zigzag(s[i] - predict(s, i, columns, o)));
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
    /* Byte k of every residual together: the high bytes of small residuals are runs of 0. */
    for (size_t i = 0; i < n; i++) {
        uint32_t z = zigzag(s[i] - predict(s, i, columns, order));
        for (int k = 0; k < 4; k++)
            shuffled[(size_t)k * n + i] = (unsigned char)(z >> (8 * k));
    }
    memcpy(b, "PLS1", 4);
    b[4] = BLOB_TYPE_F32;
    b[5] = order == 2 ? BLOB_CODEC_DELTA2 : BLOB_CODEC_DELTA1;
    put_u16(b + 6, (unsigned)columns);
    put_u64(b + 8, n);
    size_t z = ZSTD_compress(b + BLOB_HEADER, bound, shuffled, raw, BLOB_ZSTD_LEVEL);
    free(shuffled);
    if (ZSTD_isError(z)) {
        free(b);
        return BLOB_E_NOMEM;
    }
    *out = b;
    *len = BLOB_HEADER + z;
    return BLOB_OK;
}

int blob_encode(const double *v, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    if (columns == 0 || columns > 65535)
        columns = 1;
    uint32_t *s = malloc((n ? n : 1) * sizeof *s);
    if (!s)
        return BLOB_E_NOMEM;
    for (size_t i = 0; i < n; i++)
        s[i] = ordered(f32_bits((float)v[i]));
    int rc = encode_bits(s, n, columns, out, len);
    free(s);
    return rc;
}

int blob_encode_f32(const float *v, size_t n, size_t columns, unsigned char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    if (columns == 0 || columns > 65535)
        columns = 1;
    uint32_t *s = malloc((n ? n : 1) * sizeof *s);
    if (!s)
        return BLOB_E_NOMEM;
    for (size_t i = 0; i < n; i++)
        s[i] = ordered(f32_bits(v[i]));
    int rc = encode_bits(s, n, columns, out, len);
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

/* Decodes into float32 bits (bits[n]); legacy float64 BLOBs are not handled here. */
static int decode_bits(const unsigned char *b, size_t len, size_t n, uint32_t *bits)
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
    size_t got = ZSTD_decompress(shuffled, raw, payload, plen);
    if (ZSTD_isError(got) || got != raw) {
        free(shuffled);
        return BLOB_E_CORRUPT;
    }
    /* Undo the shuffle, then the predictor, frame by frame: the values a prediction needs
     * are restored before it. */
    for (size_t i = 0; i < n; i++) {
        uint32_t u = 0;
        for (int k = 0; k < 4; k++)
            u |= (uint32_t)shuffled[(size_t)k * n + i] << (8 * k);
        bits[i] = unzigzag(u) + predict(bits, i, columns, codec == BLOB_CODEC_DELTA2 ? 2 : 1);
    }
    for (size_t i = 0; i < n; i++)
        bits[i] = ordered_inv(bits[i]);
    free(shuffled);
    return BLOB_OK;
}

int blob_decode(const void *blob, size_t len, size_t n, double *out)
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
    uint32_t *bits = malloc(n * sizeof *bits);
    if (!bits)
        return BLOB_E_NOMEM;
    int rc = decode_bits(b, len, n, bits);
    if (rc == BLOB_OK)
        for (size_t i = 0; i < n; i++)
            out[i] = (double)bits_f32(bits[i]);
    free(bits);
    return rc;
}

int blob_decode_f32(const void *blob, size_t len, size_t n, float *out)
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
    uint32_t *bits = malloc(n * sizeof *bits);
    if (!bits)
        return BLOB_E_NOMEM;
    int rc = decode_bits(b, len, n, bits);
    if (rc == BLOB_OK)
        for (size_t i = 0; i < n; i++)
            out[i] = bits_f32(bits[i]);
    free(bits);
    return rc;
}

int blob_encode_u8(const unsigned char *v, size_t n, unsigned char **out, size_t *len)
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
    size_t z = ZSTD_compress(b + BLOB_HEADER, bound, v, n, BLOB_ZSTD_LEVEL);
    if (ZSTD_isError(z)) {
        free(b);
        return BLOB_E_NOMEM;
    }
    *out = b;
    *len = BLOB_HEADER + z;
    return BLOB_OK;
}

int blob_decode_u8(const void *blob, size_t len, size_t n, unsigned char *out)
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
    size_t got = ZSTD_decompress(out, n, b + BLOB_HEADER, len - BLOB_HEADER);
    return ZSTD_isError(got) || got != n ? BLOB_E_CORRUPT : BLOB_OK;
}
