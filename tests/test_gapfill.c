/* test_gapfill.c - cubic-spline gap filling (src/kin/gapfill.c, MODEL.md 6).
 *
 * The expected fills come from a natural cubic spline written here (tridiagonal solve for
 * the knot second derivatives), not from GSL; the smooth-signal bound is derived from a
 * Taylor cubic and the spline's Lebesgue constant, both computed with that second
 * implementation.  The file includes gapfill.c to provoke the GSL failure path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "kin_testutil.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/gapfill.c"

/* Independent natural cubic spline through (t[k], y[k]), k < m (3 <= m <= 16). */
typedef struct {
    size_t m;
    double t[16], y[16], M[16];
} nspline;

static void nspline_init(nspline *s, const double *t, const double *y, size_t m)
{
    assert_true(m >= 3 && m <= 16);
    s->m = m;
    memcpy(s->t, t, m * sizeof *t);
    memcpy(s->y, y, m * sizeof *y);
    double diag[16], up[16], rhs[16];
    s->M[0] = s->M[m - 1] = 0.0;
    for (size_t i = 1; i + 1 < m; i++) {
        double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
        diag[i] = 2.0 * (h0 + h1);
        up[i] = h1;
        rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    }
    /* Thomas algorithm; the sub-diagonal of row i is h_{i-1}. */
    for (size_t i = 2; i + 1 < m; i++) {
        double lo = t[i] - t[i - 1];
        double r = lo / diag[i - 1];
        diag[i] -= r * up[i - 1];
        rhs[i] -= r * rhs[i - 1];
    }
    for (size_t i = m - 2; i >= 1; i--) {
        double v = rhs[i];
        if (i + 2 < m)
            v -= up[i] * s->M[i + 1];
        s->M[i] = v / diag[i];
    }
}

static double nspline_eval(const nspline *s, double x)
{
    size_t i = 0;
    while (i + 2 < s->m && x > s->t[i + 1])
        i++;
    double h = s->t[i + 1] - s->t[i], a = (s->t[i + 1] - x) / h, b = (x - s->t[i]) / h;
    return a * s->y[i] + b * s->y[i + 1] +
           ((a * a * a - a) * s->M[i] + (b * b * b - b) * s->M[i + 1]) * h * h / 6.0;
}

static void test_strerror(void **state)
{
    (void)state;
    const char *unknown = kin_gapfill_strerror(99);
    assert_string_equal(unknown, kin_gapfill_strerror(-1));
    for (int c = 0; c < KIN_GAPFILL_ECOUNT; c++) {
        assert_non_null(kin_gapfill_strerror(c));
        assert_true(strcmp(kin_gapfill_strerror(c), unknown) != 0);
        for (int d = 0; d < c; d++)
            assert_true(strcmp(kin_gapfill_strerror(c), kin_gapfill_strerror(d)) != 0);
    }
}

static void test_errors(void **state)
{
    (void)state;
    double x[3] = {1, 2, 3};
    kin_gapfill_stats st;
    assert_int_equal(kin_gapfill_fill(NULL, NULL, 3, 5, &st), KIN_GAPFILL_EINVAL);
    assert_int_equal(kin_gapfill_fill(x, NULL, 0, 5, &st), KIN_GAPFILL_EINVAL);
    assert_int_equal(kin_gapfill_fill_xyz(NULL, NULL, 1, 5, &st), KIN_GAPFILL_EINVAL);
    assert_int_equal(kin_gapfill_fill_xyz(x, NULL, SIZE_MAX / 4, 5, &st), KIN_GAPFILL_ENOMEM);
    /* Knots out of order make GSL fail; the module reports it rather than aborting. */
    double t[4] = {3.0, 2.0, 5.0, 6.0}, sig[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    assert_int_equal(kin_gapfill_spline(sig, 1, t, 4, 4, 5), KIN_GAPFILL_EGSL);
}

/* The trial of the issue: a 5-frame gap (filled, equal to the independent spline through
 * the 4 + 4 support frames, and within the derived bound of the smooth signal) and a
 * 40-frame gap (left NaN, counted). */
static void test_5_and_40_frame_gaps(void **state)
{
    (void)state;
    const size_t n = 300, max_gap = 10;
    const double fs = 200.0, A = 0.0871, om = 2.0 * M_PI * 1.9, c0 = 0.512;
    double *x = malloc(n * sizeof *x), *truth = malloc(n * sizeof *truth);
    unsigned char *v = malloc(n);
    assert_non_null(x);
    assert_non_null(truth);
    assert_non_null(v);
    for (size_t i = 0; i < n; i++) {
        truth[i] = x[i] = c0 + A * sin(om * (double)i / fs + 0.3);
        v[i] = 1;
    }
    const size_t a0 = 60, a1 = 65, b0 = 150, b1 = 190;
    for (size_t i = a0; i < a1; i++) {
        v[i] = 0;
        x[i] = 1e9; /* a stale value behind the mask must not leak into the result */
    }
    for (size_t i = b0; i < b1; i++)
        x[i] = NAN;
    kin_gapfill_stats st;
    assert_int_equal(kin_gapfill_fill(x, v, n, max_gap, &st), KIN_GAPFILL_OK);
    assert_int_equal(st.gaps_filled, 1);
    assert_int_equal(st.frames_filled, 5);
    assert_int_equal(st.gaps_left, 1);
    assert_int_equal(st.frames_left, 40);
    assert_int_equal(st.edge_gaps, 0);
    assert_int_equal(st.unsupported_gaps, 0);
    for (size_t i = b0; i < b1; i++) {
        assert_true(isnan(x[i]));
        assert_int_equal(v[i], 0);
    }
    for (size_t i = 0; i < n; i++)
        if (i < a0 || (i >= a1 && i < b0) || i >= b1)
            assert_true(x[i] == truth[i] && v[i] == 1);

    /* Second implementation through the same support frames. */
    double t[8], y[8];
    for (size_t k = 0; k < 4; k++) {
        t[k] = (double)(a0 - 4 + k);
        t[4 + k] = (double)(a1 + k);
    }
    for (size_t k = 0; k < 8; k++)
        y[k] = truth[(size_t)t[k]];
    nspline s;
    nspline_init(&s, t, y, 8);
    for (size_t i = a0; i < a1; i++) {
        assert_int_equal(v[i], 1);
        KT_NEAR(x[i], nspline_eval(&s, (double)i), 1e-12);
    }

    /* Bound: with p the Taylor cubic of f at the gap centre tc, f = p + r with
     * |r(t)| <= A (om |t - tc| / fs)^4 / 24 on the support window.  The spline is linear in
     * the data, so |S f - f| <= |S p - p| + (1 + Lambda) max|r|, Lambda = max over the gap
     * of sum_k |L_k(t)| (cardinal splines).  S p and L_k come from the second
     * implementation. */
    double tc = 0.5 * (double)(a0 + a1 - 1), R = 0.0;
    for (size_t k = 0; k < 8; k++) {
        double d = om * fabs(t[k] - tc) / fs;
        if (A * pow(d, 4) / 24.0 > R)
            R = A * pow(d, 4) / 24.0;
    }
    double ph = om * tc / fs + 0.3, w = om / fs;
    double f0 = c0 + A * sin(ph), f1 = A * w * cos(ph), f2 = -A * w * w * sin(ph),
           f3 = -A * w * w * w * cos(ph);
    double yp[8];
    for (size_t k = 0; k < 8; k++) {
        double d = t[k] - tc;
        yp[k] = f0 + f1 * d + f2 * d * d / 2.0 + f3 * d * d * d / 6.0;
    }
    nspline sp;
    nspline_init(&sp, t, yp, 8);
    nspline card[8];
    for (size_t k = 0; k < 8; k++) {
        double e[8] = {0};
        e[k] = 1.0;
        nspline_init(&card[k], t, e, 8);
    }
    for (size_t i = a0; i < a1; i++) {
        double d = (double)i - tc, lam = 0.0;
        double pv = f0 + f1 * d + f2 * d * d / 2.0 + f3 * d * d * d / 6.0;
        for (size_t k = 0; k < 8; k++)
            lam += fabs(nspline_eval(&card[k], (double)i));
        double bound = fabs(nspline_eval(&sp, (double)i) - pv) + (1.0 + lam) * R;
        assert_true(fabs(x[i] - truth[i]) <= bound);
        assert_true(bound < 0.01 * A); /* the bound itself is meaningful */
    }
    free(x);
    free(truth);
    free(v);
}

/* A linear signal is reproduced exactly (natural end conditions hold for a line). */
static void test_linear_exact(void **state)
{
    (void)state;
    double x[40];
    for (size_t i = 0; i < 40; i++)
        x[i] = -1.37 + 0.0219 * (double)i;
    for (size_t i = 17; i < 24; i++)
        x[i] = NAN;
    kin_gapfill_stats st;
    assert_int_equal(kin_gapfill_fill(x, NULL, 40, 7, &st), KIN_GAPFILL_OK);
    assert_int_equal(st.gaps_filled, 1);
    for (size_t i = 0; i < 40; i++)
        KT_NEAR(x[i], -1.37 + 0.0219 * (double)i, 1e-13);
}

/* Edge gaps are never filled; a gap with one valid neighbour on a side is unsupported;
 * support stops at the neighbouring gap and uses only frames valid on input. */
static void test_edges_and_support(void **state)
{
    (void)state;
    const size_t n = 40;
    double x[40], y0[40];
    unsigned char v[40];
    for (size_t i = 0; i < n; i++) {
        y0[i] = x[i] = 0.3 * (double)i * (double)i - 0.01 * pow((double)i, 3.0);
        v[i] = 1;
    }
    /* {0,1}, {38,39}: edge gaps, though short.  {10}: right side only frame 11 ->
     * unsupported.  {12,13}: left side only frame 11 -> unsupported.  {20,21,22}: support
     * 16-19 and 23-24 (stops at 25).  {25}: support 23-24 (22 was filled, not valid on
     * input) and 26-29. */
    const size_t bad[] = {0, 1, 38, 39, 10, 12, 13, 20, 21, 22, 25};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
        v[bad[k]] = 0;
    kin_gapfill_stats st;
    assert_int_equal(kin_gapfill_fill(x, v, n, 5, &st), KIN_GAPFILL_OK);
    assert_int_equal(st.edge_gaps, 2);
    assert_int_equal(st.unsupported_gaps, 2);
    assert_int_equal(st.gaps_left, 4);
    assert_int_equal(st.frames_left, 7);
    assert_int_equal(st.gaps_filled, 2);
    assert_int_equal(st.frames_filled, 4);
    const size_t left[] = {0, 1, 38, 39, 10, 12, 13};
    for (size_t k = 0; k < sizeof left / sizeof left[0]; k++)
        assert_true(isnan(x[left[k]]) && v[left[k]] == 0);
    double ta[6] = {16, 17, 18, 19, 23, 24}, tb[6] = {23, 24, 26, 27, 28, 29}, ya[6], yb[6];
    for (size_t k = 0; k < 6; k++) {
        ya[k] = y0[(size_t)ta[k]];
        yb[k] = y0[(size_t)tb[k]];
    }
    nspline sa, sb;
    nspline_init(&sa, ta, ya, 6);
    nspline_init(&sb, tb, yb, 6);
    for (size_t i = 20; i < 23; i++)
        KT_NEAR(x[i], nspline_eval(&sa, (double)i), 1e-12);
    KT_NEAR(x[25], nspline_eval(&sb, 25.0), 1e-12);
    assert_true(v[20] && v[21] && v[22] && v[25]);
}

/* max_gap bounds the filled length exactly; max_gap 0 fills nothing; an all-invalid signal
 * is one edge gap. */
static void test_max_gap(void **state)
{
    (void)state;
    double x[30];
    kin_gapfill_stats st;
    for (size_t len = 5; len <= 7; len++) {
        for (size_t i = 0; i < 30; i++)
            x[i] = i >= 10 && i < 10 + len ? NAN : sin(0.2 * (double)i);
        assert_int_equal(kin_gapfill_fill(x, NULL, 30, 6, &st), KIN_GAPFILL_OK);
        assert_int_equal(st.gaps_filled, len <= 6 ? 1 : 0);
        assert_int_equal(st.gaps_left, len <= 6 ? 0 : 1);
        assert_true(isnan(x[10]) == (len > 6));
    }
    for (size_t i = 0; i < 30; i++)
        x[i] = i == 15 ? NAN : 1.0;
    assert_int_equal(kin_gapfill_fill(x, NULL, 30, 0, &st), KIN_GAPFILL_OK);
    assert_int_equal(st.gaps_left, 1);
    assert_true(isnan(x[15]));
    for (size_t i = 0; i < 30; i++)
        x[i] = NAN;
    assert_int_equal(kin_gapfill_fill(x, NULL, 30, 50, &st), KIN_GAPFILL_OK);
    assert_int_equal(st.gaps_left, 1);
    assert_int_equal(st.edge_gaps, 1);
    assert_int_equal(st.frames_left, 30);
    assert_int_equal(kin_gapfill_fill(x, NULL, 30, 50, NULL), KIN_GAPFILL_OK);
}

/* xyz: a frame with one bad coordinate is a gap for all three; each coordinate is filled
 * as its own signal with the same mask. */
static void test_xyz(void **state)
{
    (void)state;
    const size_t n = 50;
    double xyz[150], c[50];
    unsigned char v[50], vc[50];
    for (size_t i = 0; i < n; i++) {
        for (size_t k = 0; k < 3; k++)
            xyz[3 * i + k] = cos(0.11 * (double)i * (double)(k + 1)) + (double)k;
        v[i] = 1;
    }
    xyz[3 * 20 + 2] = NAN;
    v[21] = 0;
    xyz[3 * 22 + 0] = INFINITY;
    kin_gapfill_stats st;
    assert_int_equal(kin_gapfill_fill_xyz(xyz, v, n, 3, &st), KIN_GAPFILL_OK);
    assert_int_equal(st.gaps_filled, 1);
    assert_int_equal(st.frames_filled, 3);
    for (size_t k = 0; k < 3; k++) {
        for (size_t i = 0; i < n; i++) {
            c[i] = cos(0.11 * (double)i * (double)(k + 1)) + (double)k;
            vc[i] = !(i >= 20 && i <= 22);
        }
        assert_int_equal(kin_gapfill_fill(c, vc, n, 3, NULL), KIN_GAPFILL_OK);
        for (size_t i = 0; i < n; i++)
            assert_true(c[i] == xyz[3 * i + k]);
    }
    assert_true(v[20] && v[21] && v[22]);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_5_and_40_frame_gaps),
        cmocka_unit_test(test_linear_exact),
        cmocka_unit_test(test_edges_and_support),
        cmocka_unit_test(test_max_gap),
        cmocka_unit_test(test_xyz),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
