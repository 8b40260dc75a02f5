/* test_blob.c - the stored layout of per-frame series (src/base/blob.h).
 *
 * Expected values come from the C conversion itself: a stored value must read back as
 * exactly (double)(float)x, the nearest float32, and legacy BLOBs (raw float64, raw float32,
 * as pitchlab wrote them before) as the bytes say.  Compression is checked on a smooth
 * series, where the predictor must pay off, and damage is provoked byte by byte. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/blob.h"

static void fill(double *v, size_t frames, size_t cols, unsigned seed)
{
    srand(seed);
    for (size_t f = 0; f < frames; f++)
        for (size_t c = 0; c < cols; c++)
            v[f * cols + c] = (c + 1.37) * sin(0.013 * (double)f * (double)(c + 1) + 0.4 * (double)c) +
                              1e-4 * ((double)rand() / RAND_MAX - 0.5);
}

static void test_round_trip_is_float32(void **state)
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
    v[40] = 1e-40; /* a float32 subnormal */
    v[41] = 3.5e38;
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode(v, n, cols, &b, &len), BLOB_OK);
    assert_int_equal(blob_count(b, len, 8), n);
    assert_int_equal(blob_decode(b, len, n, back), BLOB_OK);
    for (size_t i = 0; i < n; i++) {
        if (i == 5) {
            assert_true(isnan(back[i]));
            continue;
        }
        double want = (double)(float)v[i];
        assert_memory_equal(&back[i], &want, sizeof want);
    }
    /* Sinusoids with white noise of 1e-4: the noise fills the low 10-20 bits of each value
     * (more where a column crosses 0 and float32's steps shrink), which no lossless coder
     * removes; what the prediction takes away is the rest (measured 0.74 of raw float32; the
     * xor-previous-frame coder it replaced gave 0.79). */
    assert_true(len < 0.75 * 4 * n);
    free(b);
    free(v);
    free(back);
}

static void test_one_column_and_empty(void **state)
{
    (void)state;
    double v[3] = {2.385, -7.25, 1e6 + 0.5}, back[3];
    unsigned char *b;
    size_t len;
    assert_int_equal(blob_encode(v, 3, 1, &b, &len), BLOB_OK);
    assert_int_equal(blob_decode(b, len, 3, back), BLOB_OK);
    for (int i = 0; i < 3; i++)
        assert_true(back[i] == (double)(float)v[i]);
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
    /* A straight line is order 2's exact prediction up to float32 rounding. */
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
        cmocka_unit_test(test_round_trip_is_float32), cmocka_unit_test(test_one_column_and_empty),
        cmocka_unit_test(test_legacy_layouts), cmocka_unit_test(test_damage), cmocka_unit_test(test_f32_and_predictable),
        cmocka_unit_test(test_bytes),        cmocka_unit_test(test_strerror),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
