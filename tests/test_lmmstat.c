/* test_lmmstat.c - the leaf summaries of stats/lmmstat.h that have closed forms: Wald
 * intervals, the likelihood-ratio test, binned residuals and normal QQ points (R's ppoints and
 * quantile type 7, values computed here by hand), and argument errors.  The fitted-model
 * summaries (R^2, ICC, profile intervals) are checked against R in test_fitstats.c. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>

#include "stats/lmmstat.h"

static void test_wald_lrt(void **state)
{
    (void)state;
    double lo, hi;
    stats_lmmstat_wald(10, 2, 0.95, &lo, &hi);
    assert_true(fabs(lo - (10 - 2 * 1.959963984540054)) < 1e-12);
    assert_true(fabs(hi - (10 + 2 * 1.959963984540054)) < 1e-12);
    stats_lmmstat_wald(0, 1, 0.9, &lo, &hi);
    assert_true(fabs(hi - 1.6448536269514722) < 1e-12);
    double chisq, df, p;
    /* chi-square with 2 df: P[X > x] = exp(-x / 2) */
    assert_int_equal(stats_lmmstat_lrt(110, 4, 100, 6, &chisq, &df, &p), STATS_LMM_OK);
    assert_true(chisq == 10 && df == 2);
    assert_true(fabs(p - exp(-5)) < 1e-15);
    /* a larger model with a higher deviance (optimizer noise) prints chisq 0, p 1 */
    assert_int_equal(stats_lmmstat_lrt(100, 4, 100.5, 5, &chisq, &df, &p), STATS_LMM_OK);
    assert_true(chisq == 0 && p == 1);
    assert_int_equal(stats_lmmstat_lrt(100, 5, 90, 5, &chisq, &df, &p), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmmstat_lrt(NAN, 4, 90, 5, &chisq, &df, &p), STATS_LMM_E_ARG);
}

static void test_binned(void **state)
{
    (void)state;
    /* fitted 1..10 in reverse order, residual = fitted mod 2: bins of 2 and 3 rows */
    double f[10], r[10], bx[4], by[4], bsd[4];
    for (int i = 0; i < 10; i++) {
        f[i] = 10 - i;
        r[i] = (double)((10 - i) % 2);
    }
    size_t nb;
    assert_int_equal(stats_lmmstat_binned_residuals(f, r, 10, 4, bx, by, bsd, &nb), STATS_LMM_OK);
    assert_int_equal(nb, 4);
    /* bins [0,2) [2,5) [5,7) [7,10) of the sorted fitted 1..10 */
    const double wx[4] = {1.5, 4, 6.5, 9}, wy[4] = {0.5, 2.0 / 3, 0.5, 1.0 / 3};
    for (int b = 0; b < 4; b++) {
        assert_true(fabs(bx[b] - wx[b]) < 1e-15);
        assert_true(fabs(by[b] - wy[b]) < 1e-15);
    }
    assert_true(fabs(bsd[0] - sqrt(0.5)) < 1e-15);
    assert_true(fabs(bsd[1] - sqrt(1.0 / 3)) < 1e-15); /* residuals 1, 0, 1 at fitted 3, 4, 5: variance 1/3 */
    /* more bins than rows: one per row, SD 0 */
    double bx2[12], by2[12], bsd2[12];
    assert_int_equal(stats_lmmstat_binned_residuals(f, r, 10, 12, bx2, by2, bsd2, &nb), STATS_LMM_OK);
    assert_int_equal(nb, 10);
    assert_true(bsd2[3] == 0 && bx2[3] == 4);
    r[2] = NAN;
    assert_int_equal(stats_lmmstat_binned_residuals(f, r, 10, 4, bx, by, bsd, &nb), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmmstat_binned_residuals(f, r, 1, 4, bx, by, bsd, &nb), STATS_LMM_E_ARG);
}

static void test_qq(void **state)
{
    (void)state;
    /* five residuals: ppoints(5) = (i - 3/8) / 5.25, qnorm of them (R: qnorm(ppoints(5))) */
    const double r[5] = {3, -1, 0, 2, 1};
    double th[5], sm[5];
    size_t m;
    assert_int_equal(stats_lmmstat_qq(r, 5, 100, th, sm, &m), STATS_LMM_OK);
    assert_int_equal(m, 5);
    const double q5[5] = {-1.17976111761186031, -0.49720057068155399, 0, 0.49720057068155399, 1.17976111761186031};
    double sd = sqrt(2.5); /* mean 1, sum of squares 10, n - 1 = 4 */
    const double sorted[5] = {-1, 0, 1, 2, 3};
    for (int i = 0; i < 5; i++) {
        assert_true(fabs(th[i] - q5[i]) < 1e-9);
        assert_true(fabs(sm[i] - (sorted[i] - 1) / sd) < 1e-15);
    }
    /* 101 values 0..100 thinned to 11 points, a = 1/2: p = (i - 1/2) / 11, the type-7
     * quantile of 0..100 is 100 p exactly */
    double v[101], th2[11], sm2[11];
    for (int i = 0; i <= 100; i++)
        v[i] = 100 - i;
    assert_int_equal(stats_lmmstat_qq(v, 101, 11, th2, sm2, &m), STATS_LMM_OK);
    assert_int_equal(m, 11);
    double sd2 = sqrt(101.0 * 102.0 / 12.0); /* SD of 0..100 with n - 1: sqrt(n (n + 1) / 12) */
    for (int i = 0; i < 11; i++) {
        double p = (i + 0.5) / 11;
        assert_true(fabs(sm2[i] - (100 * p - 50) / sd2) < 1e-12);
    }
    assert_true(fabs(th2[5]) < 1e-15);
    const double flat[3] = {2, 2, 2};
    assert_int_equal(stats_lmmstat_qq(flat, 3, 3, th, sm, &m), STATS_LMM_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wald_lrt),
        cmocka_unit_test(test_binned),
        cmocka_unit_test(test_qq),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
