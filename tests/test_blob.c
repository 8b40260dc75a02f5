/* test_blob.c - the stored layout of per-frame series (src/base/blob.h).
 *
 * Expected values are computed here from the layout's definition, not by the codec: a
 * derived value must read back as the nearest multiple of its column's step 2^e, with e
 * found by log2 of the column's largest magnitude (floor(log2 M) - 16), a float32 series as
 * its bits, legacy BLOBs (raw float64, raw float32, as pitchlab wrote them before) as the
 * bytes say.  Compression is checked on a smooth series, where the predictor must pay off,
 * a relative series against its reference, and damage is provoked byte by byte. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/blob.h"
#include <zstd.h>

static void fill(double *v, size_t frames, size_t cols, unsigned seed)
{
    srand(seed);
    for (size_t f = 0; f < frames; f++)
        for (size_t c = 0; c < cols; c++)
            v[f * cols + c] = (c + 1.37) * sin(0.013 * (double)f * (double)(c + 1) + 0.4 * (double)c) +
                              1e-4 * ((double)rand() / RAND_MAX - 0.5);
}

/* The grid of a column, by the definition in blob.h, computed independently of blob.c. */
static double grid_value(const double *v, size_t frames, size_t cols, size_t c, double x)
{
    double m = 0;
    for (size_t f = 0; f < frames; f++)
        if (isfinite(v[f * cols + c]) && fabs(v[f * cols + c]) > m)
            m = fabs(v[f * cols + c]);
    if (m == 0)
        return round(x);
    double step = pow(2.0, floor(log2(m)) - 16);
    assert_true(step <= m / 65536.0 && step > m / 131072.0);
    return nearbyint(x / step) * step;
}

static void test_round_trip_on_grid(void **state)
{
    (void)state;
    const size_t frames = 1201, cols = 13, n = frames * cols;
    double *v = malloc(n * sizeof *v), *back = malloc(n * sizeof *back);
    assert_non_null(v);
    assert_non_null(back);
    fill(v, frames, cols, 3);
    v[5] = NAN;
    v[17] = 0.0;
    v[18] = -0.0;
    v[40] = 1e-40; /* far below its column's step: 0 */
    v[41] = INFINITY; /* not finite: missing */
    for (size_t f = 0; f < frames; f++)
        v[f * cols + 12] = 0.0; /* a column of zeros */
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode(v, n, cols, &b, &len), BLOB_OK);
    assert_int_equal(blob_count(b, len, 8), n);
    assert_false(blob_is_relative(b, len));
    assert_int_equal(blob_decode(b, len, n, back), BLOB_OK);
    for (size_t i = 0; i < n; i++) {
        if (i == 5 || i == 41) {
            assert_true(isnan(back[i]));
            continue;
        }
        double want = grid_value(v, frames, cols, i % cols, v[i]);
        assert_true(back[i] == want);
        assert_true(fabs(back[i] - v[i]) <= 7.63e-6 * (i % cols + 1.37) + 1e-4);
    }
    /* Sinusoids with white noise of 1e-4 (about 2^-14 of the largest column's scale): the
     * noise costs its bits; the rest the prediction takes away (measured 0.47 of raw float32;
     * float32 values with the same prediction took 0.74). */
    assert_true(len < 0.5 * 4 * n);
    free(b);
    /* The same BLOB through blob_decode_f32: the grid values rounded to float32. */
    float *f = malloc(n * sizeof *f);
    assert_non_null(f);
    assert_int_equal(blob_decode_f32(b = NULL, 0, 0, f), BLOB_OK);
    assert_int_equal(blob_encode(v, n, cols, &b, &len), BLOB_OK);
    assert_int_equal(blob_decode_f32(b, len, n, f), BLOB_OK);
    for (size_t i = 0; i < n; i++)
        assert_true(i == 5 || i == 41 ? isnan(f[i]) : f[i] == (float)back[i]);
    free(f);
    free(b);
    free(v);
    free(back);
}

/* A series stored relative to a close reference: its values on the reference's grid, far
 * smaller than standalone; unreadable without that very reference; resolved to stand alone
 * with the same values; and stored standalone when the reference's grid is coarser. */
static void test_relative(void **state)
{
    (void)state;
    const size_t frames = 900, cols = 6, n = frames * cols;
    double *v = malloc(n * sizeof *v), *w = malloc(n * sizeof *w), *back = malloc(n * sizeof *back),
           *alone = malloc(n * sizeof *alone);
    assert_non_null(v);
    assert_non_null(w);
    assert_non_null(back);
    assert_non_null(alone);
    fill(v, frames, cols, 5);
    for (size_t i = 0; i < n; i++)
        w[i] = v[i] + (i / cols < 300 ? 1e-3 * sin(0.02 * (double)(i / cols)) : 1e-12);
    w[7] = NAN;
    unsigned char *ref, *rel, *solo, *res;
    size_t reflen, rellen, sololen, reslen;
    assert_int_equal(blob_encode(v, n, cols, &ref, &reflen), BLOB_OK);
    assert_int_equal(blob_encode(w, n, cols, &solo, &sololen), BLOB_OK);
    assert_int_equal(blob_encode_ref(w, n, cols, ref, reflen, &rel, &rellen), BLOB_OK);
    assert_true(blob_is_relative(rel, rellen));
    assert_true(rellen < sololen / 4);
    assert_int_equal(blob_decode_ref(rel, rellen, ref, reflen, n, back), BLOB_OK);
    for (size_t i = 0; i < n; i++) {
        if (i == 7) {
            assert_true(isnan(back[i]));
            continue;
        }
        /* On the reference's grid (v's columns' largest magnitudes). */
        assert_true(back[i] == grid_value(v, frames, cols, i % cols, w[i]));
    }
    /* Without its reference, or with another one (or a damaged one), it does not read. */
    assert_int_equal(blob_decode(rel, rellen, n, back), BLOB_E_REF);
    assert_int_equal(blob_decode_ref(rel, rellen, NULL, 0, n, back), BLOB_E_REF);
    assert_int_equal(blob_decode_ref(rel, rellen, solo, sololen, n, back), BLOB_E_REF);
    ref[reflen - 1] ^= 1;
    assert_int_equal(blob_decode_ref(rel, rellen, ref, reflen, n, back), BLOB_E_REF);
    ref[reflen - 1] ^= 1;
    /* Resolved, it stands alone with the same values bit for bit. */
    assert_int_equal(blob_decode_ref(rel, rellen, ref, reflen, n, alone), BLOB_OK);
    assert_int_equal(blob_resolve(rel, rellen, ref, reflen, &res, &reslen), BLOB_OK);
    assert_false(blob_is_relative(res, reslen));
    assert_int_equal(blob_decode(res, reslen, n, back), BLOB_OK);
    for (size_t i = 0; i < n; i++)
        assert_true(i == 7 ? isnan(back[i]) : back[i] == alone[i]);
    unsigned char *again;
    size_t againlen;
    assert_int_equal(blob_resolve(res, reslen, ref, reflen, &again, &againlen), BLOB_E_CORRUPT);
    assert_int_equal(blob_resolve(rel, rellen, solo, sololen, &again, &againlen), BLOB_E_REF);
    free(res);
    free(rel);
    /* A reference on a coarser grid (10 times larger values), or of another shape: standalone. */
    for (size_t i = 0; i < n; i++)
        back[i] = 10 * v[i];
    unsigned char *coarse;
    size_t coarselen;
    assert_int_equal(blob_encode(back, n, cols, &coarse, &coarselen), BLOB_OK);
    assert_int_equal(blob_encode_ref(w, n, cols, coarse, coarselen, &rel, &rellen), BLOB_OK);
    assert_false(blob_is_relative(rel, rellen));
    assert_true(rellen == sololen && memcmp(rel, solo, sololen) == 0);
    free(rel);
    assert_int_equal(blob_encode_ref(w, n, 3, ref, reflen, &rel, &rellen), BLOB_OK);
    assert_false(blob_is_relative(rel, rellen));
    free(rel);
    free(coarse);
    free(solo);
    free(ref);
    free(v);
    free(w);
    free(back);
    free(alone);
}

static void test_one_column_and_empty(void **state)
{
    (void)state;
    double v[3] = {2.385, -7.25, 1e6 + 0.5}, back[3];
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode(v, 3, 1, &b, &len), BLOB_OK);
    assert_int_equal(blob_decode(b, len, 3, back), BLOB_OK);
    /* M = 1e6 + 0.5: step 2^(19 - 16) = 8. */
    assert_true(back[0] == 0 && back[1] == -8 && back[2] == 1e6);
    /* A wrong expected count is a size error, not a short read. */
    assert_int_equal(blob_decode(b, len, 2, back), BLOB_E_SIZE);
    assert_int_equal(blob_decode(b, len, 4, back), BLOB_E_SIZE);
    free(b);
    assert_int_equal(blob_encode(v, 0, 5, &b, &len), BLOB_OK);
    assert_int_equal(blob_count(b, len, 8), 0);
    assert_int_equal(blob_decode(b, len, 0, back), BLOB_OK);
    free(b);
    assert_int_equal(blob_decode(NULL, 0, 0, back), BLOB_OK);
    assert_int_equal(blob_decode(NULL, 0, 1, back), BLOB_E_SIZE);
}

static void test_legacy_layouts(void **state)
{
    (void)state;
    /* Raw little-endian float64 and float32, written byte by byte here. */
    double want[2] = {1.5, -0.15625};
    unsigned char f64[16] = {0, 0, 0, 0, 0, 0, 0xf8, 0x3f, 0, 0, 0, 0, 0, 0, 0xc4, 0xbf};
    unsigned char f32[8] = {0, 0, 0xc0, 0x3f, 0, 0, 0x20, 0xbe};
    double back[2];
    assert_int_equal(blob_decode(f64, sizeof f64, 2, back), BLOB_OK);
    assert_true(back[0] == want[0] && back[1] == want[1]);
    assert_int_equal(blob_decode(f32, sizeof f32, 2, back), BLOB_OK);
    assert_true(back[0] == want[0] && back[1] == want[1]);
    /* The headed layout with raw float32 values (codec 0), written byte by byte. */
    unsigned char headed[16 + 8] = {'P', 'L', 'S', '1', 1, 0, 1, 0, 2, 0, 0, 0, 0, 0, 0, 0};
    memcpy(headed + 16, f32, sizeof f32);
    assert_int_equal(blob_count(headed, sizeof headed, 8), 2);
    assert_int_equal(blob_decode(headed, sizeof headed, 2, back), BLOB_OK);
    assert_true(back[0] == want[0] && back[1] == want[1]);
    assert_int_equal(blob_decode(headed, sizeof headed - 1, 2, back), BLOB_E_CORRUPT);
    assert_int_equal(blob_count(f64, sizeof f64, 8), 2);
    assert_int_equal(blob_count(f64, 15, 8), (size_t)-1);
    assert_int_equal(blob_decode(f64, 12, 2, back), BLOB_E_SIZE);
}

static void test_damage(void **state)
{
    (void)state;
    const size_t n = 4 * 300;
    double *v = malloc(n * sizeof *v), *back = malloc(n * sizeof *back);
    assert_non_null(v);
    assert_non_null(back);
    fill(v, 300, 4, 9);
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode(v, n, 4, &b, &len), BLOB_OK);
    unsigned char *c = malloc(len);
    assert_non_null(c);
    /* Every truncation is refused (the zstd frame carries its content size). */
    for (size_t cut = 1; cut < len; cut += 7)
        assert_int_not_equal(blob_decode(b, len - cut, n, back), BLOB_OK);
    /* A flipped header byte: the type, the codec, a zero column count. */
    size_t bad_bytes[] = {4, 5};
    for (size_t k = 0; k < 2; k++) {
        memcpy(c, b, len);
        c[bad_bytes[k]] ^= 0x40;
        assert_int_equal(blob_decode(c, len, n, back), BLOB_E_CORRUPT);
    }
    memcpy(c, b, len);
    c[6] = c[7] = 0;
    assert_int_equal(blob_decode(c, len, n, back), BLOB_E_CORRUPT);
    /* Garbage in the payload never crashes; it either fails or decodes to some numbers. */
    for (size_t i = 16; i < len; i += 3) {
        memcpy(c, b, len);
        c[i] ^= 0xa5;
        int rc = blob_decode(c, len, n, back);
        assert_true(rc == BLOB_OK || rc == BLOB_E_CORRUPT);
    }
    free(c);
    free(b);
    free(v);
    free(back);
}

/* Float32 input is stored bit for bit; a noise-free polynomial of degree 1 is predicted
 * exactly by order 2 and compresses to almost nothing; a constant column too. */
static void test_f32_and_predictable(void **state)
{
    (void)state;
    const size_t frames = 2000, n = 4 * frames;
    float *v = malloc(n * sizeof *v), *back = malloc(n * sizeof *back);
    double *d = malloc(n * sizeof *d), *dback = malloc(n * sizeof *dback);
    assert_non_null(v);
    assert_non_null(back);
    assert_non_null(d);
    assert_non_null(dback);
    for (size_t f = 0; f < frames; f++) {
        v[4 * f] = (float)(0.001 * (double)f) + 0.3f;
        v[4 * f + 1] = -1.25f;
        v[4 * f + 2] = f % 7 == 0 ? -0.0f : (float)sin(0.01 * (double)f);
        v[4 * f + 3] = f == 500 ? -1.0f : 0.5f;
    }
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode_f32(v, n, 4, &b, &len), BLOB_OK);
    assert_int_equal(blob_decode_f32(b, len, n, back), BLOB_OK);
    assert_memory_equal(v, back, n * sizeof *v);
    /* The same BLOB read as doubles gives the float32 values exactly. */
    assert_int_equal(blob_decode(b, len, n, dback), BLOB_OK);
    for (size_t i = 0; i < n; i++)
        assert_true(dback[i] == (double)v[i]);
    free(b);
    /* A straight line on the grid (steps of 2^-10, grid 2^-15) is order 2's exact prediction. */
    for (size_t i = 0; i < frames; i++)
        d[i] = 1.0 + (double)i / 1024.0;
    assert_int_equal(blob_encode(d, frames, 1, &b, &len), BLOB_OK);
    assert_true(len < 16 + 0.05 * 4 * frames);
    assert_int_equal(blob_decode(b, len, frames, dback), BLOB_OK);
    for (size_t i = 0; i < frames; i++)
        assert_true(dback[i] == d[i]);
    free(b);
    free(v);
    free(back);
    free(d);
    free(dback);
}

/* ---- the float32 layout (codecs 2 and 3) from its definition, bit for bit ---------------- */

/* blob.c's steps written as the definition states them, with the branches: the ordered bits
 * (negative values reversed below the positive ones, NaN as the one quiet NaN), the order
 * whose zigzagged residuals are shorter in bits (order 1 on a tie), the residuals' bytes
 * shuffled. */
static uint32_t ref_ordered(float f)
{
    uint32_t u;
    if (isnan(f))
        f = NAN;
    memcpy(&u, &f, sizeof u);
    return u & 0x80000000u ? ~u : u | 0x80000000u;
}

static uint32_t ref_residual(const uint32_t *s, size_t i, size_t columns, int order)
{
    uint32_t p = 0;
    if (order == 2 && i >= 2 * columns)
        p = 2u * s[i - columns] - s[i - 2 * columns];
    else if (i >= columns)
        p = s[i - columns];
    uint32_t d = s[i] - p;
    return d << 1 ^ (uint32_t)-(int32_t)(d >> 31);
}

static int ref_bits(uint32_t z)
{
    int b = 0;
    while (z) {
        b++;
        z >>= 1;
    }
    return b;
}

static uint64_t lcg;
static uint32_t lcg32(void)
{
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(lcg >> 32);
}

static void test_f32_layout_reference(void **state)
{
    (void)state;
    const size_t cols_list[] = {1, 3, 4, 13};
    const size_t frames_list[] = {0, 1, 2, 3, 50, 777};
    lcg = 5;
    for (size_t a = 0; a < sizeof cols_list / sizeof cols_list[0]; a++)
        for (size_t fr = 0; fr < sizeof frames_list / sizeof frames_list[0]; fr++)
            for (int kind = 0; kind < 3; kind++) {
                const size_t cols = cols_list[a], n = cols * frames_list[fr];
                float *v = malloc((n ? n : 1) * sizeof *v), *back = malloc((n ? n : 1) * sizeof *back);
                uint32_t *s = malloc((n ? n : 1) * sizeof *s);
                unsigned char *shuf = malloc(4 * n + 1), *raw = malloc(4 * n + 1);
                assert_true(v && back && s && shuf && raw);
                /* kind 0: smooth columns of both signs (order 2); 1: noise and steps
                 * (order 1); 2: random bit patterns (NaNs with payloads, infinities,
                 * subnormals, -0). */
                for (size_t i = 0; i < n; i++) {
                    size_t f = i / cols, c = i % cols;
                    double sign = c % 2 ? -1.0 : 1.0;
                    if (kind == 0)
                        v[i] = (float)(sign * (0.5 + (double)c) * (1.0 + sin(0.01 * (double)f + (double)c)));
                    else if (kind == 1)
                        v[i] = (float)(sign * (double)(lcg32() % 1000) * 1e-3 + (double)(f / 40));
                    else {
                        uint32_t u = lcg32();
                        memcpy(&v[i], &u, sizeof u);
                    }
                }
                if (n > 4) {
                    v[1] = -0.0f;
                    v[2] = INFINITY;
                    v[3] = -INFINITY;
                }
                uint64_t cost[3] = {0, 0, 0};
                for (size_t i = 0; i < n; i++)
                    s[i] = ref_ordered(v[i]);
                for (size_t i = 0; i < n; i++)
                    for (int o = 1; o <= 2; o++)
                        cost[o] += (uint64_t)ref_bits(ref_residual(s, i, cols, o));
                int order = cost[2] < cost[1] ? 2 : 1;
                for (size_t i = 0; i < n; i++) {
                    uint32_t z = ref_residual(s, i, cols, order);
                    for (int k = 0; k < 4; k++)
                        shuf[(size_t)k * n + i] = (unsigned char)(z >> (8 * k));
                }
                unsigned char *b;
                size_t len;
                assert_int_equal(blob_encode_f32(v, n, cols, &b, &len), BLOB_OK);
                const unsigned char head[8] = {'P', 'L', 'S', '1', 1, (unsigned char)(order == 2 ? 3 : 2),
                                               (unsigned char)cols, (unsigned char)(cols >> 8)};
                assert_memory_equal(b, head, 8);
                for (int k = 0; k < 8; k++)
                    assert_int_equal(b[8 + k], (unsigned char)((uint64_t)n >> (8 * k)));
                assert_true(len >= 16);
                size_t got = ZSTD_decompress(raw, 4 * n + 1, b + 16, len - 16);
                assert_false(ZSTD_isError(got));
                assert_int_equal(got, 4 * n);
                if (n)
                    assert_memory_equal(raw, shuf, 4 * n);
                /* Read back: the same bits, every NaN as the quiet NaN. */
                assert_int_equal(blob_decode_f32(b, len, n, back), BLOB_OK);
                for (size_t i = 0; i < n; i++) {
                    float want = isnan(v[i]) ? NAN : v[i];
                    assert_memory_equal(&back[i], &want, sizeof want);
                }
                free(b);
                free(v);
                free(back);
                free(s);
                free(shuf);
                free(raw);
            }
}

/* ---- the derived layout (codec 5) from its definition, bit for bit ----------------------- */

/* The prediction of row r from the previous min(order, r) integers h[] (a missing value
 * counts as 0), in wrapping arithmetic, as blob.h states it. */
static uint32_t ref_qpredict(const int32_t *h, size_t r, int order)
{
    if ((size_t)order > r)
        order = (int)r;
    if (order == 1)
        return (uint32_t)h[r - 1];
    if (order == 2)
        return 2u * (uint32_t)h[r - 1] - (uint32_t)h[r - 2];
    if (order == 3)
        return 3u * (uint32_t)h[r - 1] - 3u * (uint32_t)h[r - 2] + (uint32_t)h[r - 3];
    return 0;
}

static uint32_t ref_zigzag(uint32_t d)
{
    return d << 1 ^ (uint32_t)-(int32_t)(d >> 31);
}

static void test_quant_layout_reference(void **state)
{
    (void)state;
    const size_t cols_list[] = {1, 3, 13};
    const size_t rows_list[] = {1, 2, 3, 4, 9, 500};
    lcg = 11;
    for (size_t a = 0; a < sizeof cols_list / sizeof cols_list[0]; a++)
        for (size_t rr = 0; rr < sizeof rows_list / sizeof rows_list[0]; rr++) {
            const size_t cols = cols_list[a], rows = rows_list[rr], n = cols * rows;
            double *v = malloc(n * sizeof *v);
            uint32_t *q = malloc(n * sizeof *q);
            int32_t *h = malloc(rows * sizeof *h);
            unsigned char *shuf = malloc(4 * n), *raw = malloc(4 * n + 1);
            assert_true(v && q && h && shuf && raw);
            /* Column kinds by c % 7: smooth (orders 2-3), a ramp (order 2), noise (order 0),
             * a random walk (order 1), all missing, and halfway between two grid points (the
             * grid is 1 there; ties go to the even integer) of both signs. */
            double walk = 0;
            for (size_t r = 0; r < rows; r++)
                for (size_t c = 0; c < cols; c++) {
                    double x;
                    switch (c % 7) {
                    case 0: x = (1.0 + (double)c) * sin(0.02 * (double)r + (double)c); break;
                    case 1: x = -3.0 + 0.25 * (double)r; break;
                    case 2: x = (double)(lcg32() % 20001) - 10000.0; break;
                    case 3: walk += (double)(lcg32() % 201) - 100.0; x = walk; break;
                    case 4: x = NAN; break;
                    case 5: x = 65536.0 + (double)(r % 9) + 0.5; break;
                    default: x = -65536.0 - (double)(r % 9) - 0.5; break;
                    }
                    if (r == 1 && c == 0)
                        x = NAN; /* a missing value inside a column */
                    v[r * cols + c] = x;
                }
            unsigned char *b;
            size_t len;
            assert_int_equal(blob_encode(v, n, cols, &b, &len), BLOB_OK);
            const unsigned char head[6] = {'P', 'L', 'S', '1', 3, 5};
            assert_memory_equal(b, head, 6);
            assert_int_equal(b[6] | b[7] << 8, cols);
            assert_true(len >= 16 + 3 * cols);
            for (size_t c = 0; c < cols; c++) {
                /* The grid: 2^e with e = floor(log2 M) - 16, M the column's largest magnitude. */
                double m = 0;
                for (size_t r = 0; r < rows; r++)
                    if (isfinite(v[r * cols + c]) && fabs(v[r * cols + c]) > m)
                        m = fabs(v[r * cols + c]);
                int e = m > 0 ? ilogb(m) - 16 : 0;
                const unsigned char *ch = b + 16 + 3 * c;
                assert_int_equal((int16_t)(uint16_t)(ch[0] | ch[1] << 8), e);
                for (size_t r = 0; r < rows; r++) {
                    double x = v[r * cols + c];
                    q[r] = isfinite(x) ? (uint32_t)(int32_t)nearbyint(ldexp(x, -e)) : 0x80000000u;
                    h[r] = q[r] == 0x80000000u ? 0 : (int32_t)q[r];
                }
                /* The order with the fewest residual bits, the lowest on a tie. */
                uint64_t cost[4] = {0};
                for (size_t r = 0; r < rows; r++)
                    for (int o = 0; o < 4; o++)
                        cost[o] += (uint64_t)ref_bits(ref_zigzag(q[r] - ref_qpredict(h, r, o)));
                int best = 0;
                for (int o = 1; o < 4; o++)
                    if (cost[o] < cost[best])
                        best = o;
                assert_int_equal(ch[2], best);
                for (size_t r = 0; r < rows; r++) {
                    uint32_t z = ref_zigzag(q[r] - ref_qpredict(h, r, best));
                    for (int k = 0; k < 4; k++)
                        shuf[(size_t)k * n + c * rows + r] = (unsigned char)(z >> (8 * k));
                }
            }
            size_t at = 16 + 3 * cols;
            size_t got = ZSTD_decompress(raw, 4 * n + 1, b + at, len - at);
            assert_false(ZSTD_isError(got));
            assert_int_equal(got, 4 * n);
            assert_memory_equal(raw, shuf, 4 * n);
            free(b);
            free(v);
            free(q);
            free(h);
            free(shuf);
            free(raw);
        }
}

/* Byte series: zstd; the raw bytes of the layout before read too. */
static void test_bytes(void **state)
{
    (void)state;
    unsigned char m[700], back[700];
    for (size_t i = 0; i < sizeof m; i++)
        m[i] = i > 300 && i < 320 ? 0 : (unsigned char)(i % 3 == 0 ? 7 : 1);
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode_u8(m, sizeof m, &b, &len), BLOB_OK);
    assert_true(len < sizeof m / 4);
    assert_int_equal(blob_decode_u8(b, len, sizeof m, back), BLOB_OK);
    assert_memory_equal(m, back, sizeof m);
    assert_int_equal(blob_decode_u8(b, len, sizeof m - 1, back), BLOB_E_SIZE);
    /* A float32 reader refuses a byte series rather than misreading it. */
    double d[700];
    assert_int_equal(blob_decode(b, len, sizeof m, d), BLOB_E_CORRUPT);
    b[len - 1] ^= 0xff;
    assert_int_not_equal(blob_decode_u8(b, len - 1, sizeof m, back), BLOB_OK);
    free(b);
    assert_int_equal(blob_decode_u8(m, 5, 5, back), BLOB_OK);
    assert_memory_equal(m, back, 5);
    assert_int_equal(blob_decode_u8(m, 5, 6, back), BLOB_E_SIZE);
}

/* One codec context kept over many BLOBs of every kind, sizes growing and shrinking and a
 * damaged one among them, writes the same bytes as a context per call (the frames compared
 * byte for byte) and reads back the same values. */
static void test_context_reuse(void **state)
{
    (void)state;
    blob_ctx *cx;
    assert_int_equal(blob_ctx_open(&cx), BLOB_OK);
    const size_t sizes[] = {300, 4000, 17, 1, 2500, 300};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++) {
        const size_t frames = sizes[k], cols = 3 + k % 4, n = frames * cols;
        double *v = malloc(n * sizeof *v), *v2 = malloc(n * sizeof *v2), *a = malloc(n * sizeof *a),
               *b2 = malloc(n * sizeof *b2);
        float *f = malloc(n * sizeof *f), *fa = malloc(n * sizeof *fa), *fb = malloc(n * sizeof *fb);
        unsigned char *m = malloc(n), *ma = malloc(n), *mb = malloc(n);
        assert_true(v && v2 && a && b2 && f && fa && fb && m && ma && mb);
        fill(v, frames, cols, (unsigned)k + 21);
        for (size_t i = 0; i < n; i++) {
            v2[i] = v[i] + 1e-7 * (double)(i % 5);
            f[i] = (float)v[i];
            m[i] = (unsigned char)(i % 3 == 0);
        }
        unsigned char *p[2][5];
        size_t len[2][5];
        for (int w = 0; w < 2; w++) {
            blob_ctx *c = w ? cx : NULL;
            assert_int_equal(blob_encode_cx(c, v, n, cols, &p[w][0], &len[w][0]), BLOB_OK);
            assert_int_equal(blob_encode_ref_cx(c, v2, n, cols, p[w][0], len[w][0], &p[w][1], &len[w][1]), BLOB_OK);
            assert_int_equal(blob_encode_f32_cx(c, f, n, cols, &p[w][2], &len[w][2]), BLOB_OK);
            assert_int_equal(blob_encode_u8_cx(c, m, n, &p[w][3], &len[w][3]), BLOB_OK);
            assert_int_equal(blob_resolve_cx(c, p[w][1], len[w][1], p[w][0], len[w][0], &p[w][4], &len[w][4]),
                             BLOB_OK);
        }
        for (int j = 0; j < 5; j++) {
            assert_int_equal(len[0][j], len[1][j]);
            assert_memory_equal(p[0][j], p[1][j], len[0][j]);
        }
        /* A truncated frame fails on the context and leaves it fit for the next one. */
        assert_int_not_equal(blob_decode_cx(cx, p[1][0], len[1][0] - 3, n, a), BLOB_OK);
        assert_int_equal(blob_decode_cx(cx, p[1][0], len[1][0], n, a), BLOB_OK);
        assert_int_equal(blob_decode(p[0][0], len[0][0], n, b2), BLOB_OK);
        assert_memory_equal(a, b2, n * sizeof *a);
        assert_int_equal(blob_decode_ref_cx(cx, p[1][1], len[1][1], p[1][0], len[1][0], n, a), BLOB_OK);
        assert_int_equal(blob_decode_ref(p[0][1], len[0][1], p[0][0], len[0][0], n, b2), BLOB_OK);
        assert_memory_equal(a, b2, n * sizeof *a);
        assert_int_equal(blob_decode_f32_cx(cx, p[1][2], len[1][2], n, fa), BLOB_OK);
        assert_int_equal(blob_decode_f32(p[0][2], len[0][2], n, fb), BLOB_OK);
        assert_memory_equal(fa, f, n * sizeof *fa);
        assert_memory_equal(fb, f, n * sizeof *fb);
        assert_int_equal(blob_decode_u8_cx(cx, p[1][3], len[1][3], n, ma), BLOB_OK);
        assert_memory_equal(ma, m, n);
        assert_int_equal(blob_decode_u8(p[0][3], len[0][3], n, mb), BLOB_OK);
        assert_memory_equal(mb, m, n);
        for (int w = 0; w < 2; w++)
            for (int j = 0; j < 5; j++)
                free(p[w][j]);
        free(v), free(v2), free(a), free(b2), free(f), free(fa), free(fb), free(m), free(ma), free(mb);
    }
    blob_ctx_close(cx);
    blob_ctx_close(NULL);
}

/* A context keeps the integers of the standalone BLOBs it encoded and serves a relative
 * encoding from them when its reference is one of those BLOBs, byte for byte; against a
 * reference it did not encode (another series, or a copy of its own with one byte changed)
 * it decodes the reference.  Every way, the bytes are those of a context made for the call. */
static void test_context_reference_cache(void **state)
{
    (void)state;
    blob_ctx *cx;
    assert_int_equal(blob_ctx_open(&cx), BLOB_OK);
    const size_t frames = 360, cols = 13, n = frames * cols;
    double *a1 = malloc(n * sizeof *a1), *a2 = malloc(n * sizeof *a2), *v = malloc(n * sizeof *v),
           *back = malloc(n * sizeof *back);
    assert_true(a1 && a2 && v && back);
    fill(a1, frames, cols, 5);
    fill(a2, frames, cols, 6);
    for (size_t i = 0; i < n; i++)
        v[i] = a1[i] + 1e-9 * (double)(i % 7);
    unsigned char *r1, *r2, *bad, *x, *y;
    size_t l1, l2, lx, ly;
    assert_int_equal(blob_encode_cx(cx, a1, n, cols, &r1, &l1), BLOB_OK);  /* kept by cx */
    assert_int_equal(blob_encode_cx(NULL, a2, n, cols, &r2, &l2), BLOB_OK); /* not */
    assert_non_null(bad = malloc(l1));
    memcpy(bad, r1, l1);
    bad[l1 - 5] ^= 0x5a;
    const unsigned char *refs[3] = {r1, r2, bad};
    const size_t lens[3] = {l1, l2, l1};
    for (int k = 0; k < 3; k++) {
        assert_int_equal(blob_encode_ref_cx(cx, v, n, cols, refs[k], lens[k], &x, &lx), BLOB_OK);
        assert_int_equal(blob_encode_ref_cx(NULL, v, n, cols, refs[k], lens[k], &y, &ly), BLOB_OK);
        assert_int_equal(lx, ly);
        assert_memory_equal(x, y, lx);
        if (k == 0) {
            assert_true(blob_is_relative(x, lx));
            assert_int_equal(blob_decode_ref(x, lx, r1, l1, n, back), BLOB_OK);
            for (size_t i = 0; i < n; i++)
                assert_true(fabs(back[i] - v[i]) <= 1e-4 * (fabs(v[i]) + 1.0));
        }
        free(x);
        free(y);
    }
    free(r1), free(r2), free(bad), free(a1), free(a2), free(v), free(back);
    blob_ctx_close(cx);
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < BLOB_STATUS_COUNT; s++)
        assert_null(strstr(blob_strerror(s), "unknown"));
    assert_non_null(strstr(blob_strerror(BLOB_STATUS_COUNT), "unknown"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_on_grid), cmocka_unit_test(test_relative),
        cmocka_unit_test(test_one_column_and_empty),
        cmocka_unit_test(test_legacy_layouts), cmocka_unit_test(test_damage), cmocka_unit_test(test_f32_and_predictable),
        cmocka_unit_test(test_bytes),        cmocka_unit_test(test_strerror), cmocka_unit_test(test_context_reuse),
        cmocka_unit_test(test_context_reference_cache),
        cmocka_unit_test(test_f32_layout_reference),
        cmocka_unit_test(test_quant_layout_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
