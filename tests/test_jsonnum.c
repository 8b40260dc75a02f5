/* test_jsonnum.c - the JSON number lists of force_platform's text columns (src/base/jsonnum.h):
 * the text the writer gives for known values, and what the reader makes of written lists,
 * nested arrays, null, a full buffer and no text.  Expected values are the literals here. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "base/jsonnum.h"
#include "base/sbuf.h"

static void test_write(void **state)
{
    (void)state;
    sbuf b;
    sbuf_init(&b);
    const double v[] = {1, -0.5, NAN, 0.1, 1e-300};
    jsonnum_write(&b, v, 5);
    assert_string_equal(sbuf_str(&b), "[1,-0.5,null,0.10000000000000001,1e-300]");
    sbuf_reset(&b);
    jsonnum_write(&b, v, 0);
    assert_string_equal(sbuf_str(&b), "[]");
    sbuf_free(&b);
}

static void test_read(void **state)
{
    (void)state;
    double out[8];
    assert_int_equal(jsonnum_read("[1,-0.5,null,0.10000000000000001,1e3]", out, 8), 5);
    assert_true(out[0] == 1 && out[1] == -0.5 && isnan(out[2]) && out[3] == 0.1 && out[4] == 1000);
    /* A matrix stored row by row reads as its entries in order. */
    assert_int_equal(jsonnum_read("[[1, 2], [3, +4.5]]", out, 8), 4);
    assert_true(out[0] == 1 && out[1] == 2 && out[2] == 3 && out[3] == 4.5);
    /* At most cap numbers. */
    assert_int_equal(jsonnum_read("[5,6,7]", out, 2), 2);
    assert_true(out[0] == 5 && out[1] == 6);
    assert_int_equal(jsonnum_read(NULL, out, 8), 0);
    assert_int_equal(jsonnum_read("[]", out, 8), 0);
    assert_int_equal(jsonnum_read("[-]", out, 8), 0);
}

/* What the writer gives, the reader gives back exactly (%.17g is round-trip for doubles). */
static void test_round_trip(void **state)
{
    (void)state;
    double v[64], back[64];
    for (int i = 0; i < 64; i++)
        v[i] = (i % 7 == 3) ? NAN : sin(0.37 * i) * pow(10.0, (i % 11) - 5);
    sbuf b;
    sbuf_init(&b);
    jsonnum_write(&b, v, 64);
    assert_int_equal(jsonnum_read(sbuf_str(&b), back, 64), 64);
    for (int i = 0; i < 64; i++)
        assert_true(isnan(v[i]) ? isnan(back[i]) : back[i] == v[i]);
    sbuf_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_write),
        cmocka_unit_test(test_read),
        cmocka_unit_test(test_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
