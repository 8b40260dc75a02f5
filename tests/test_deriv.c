/* test_deriv.c - central-difference and smoothing-spline derivatives (src/kin/deriv.c,
 * MODEL.md 6, dissertation Eq. 89/91).
 *
 * Expected values: polynomials (exact for the difference formulas up to their order, and
 * the known h^2 f'''/6 error of Eq. 89 on a cubic), the closed-form difference quotients
 * of a sinusoid (sin(w h)/h and 2 (cos(w h) - 1)/h^2 factors), and, for the smoothing
 * spline, a dense second implementation in the "values" form s = (I + lambda Q R^-1 Q^T)^-1 y
 * solved with GSL's LU, the least-squares line as lambda grows, and the continuous-limit
 * gain 1/2 at the cutoff of kin_deriv_spline_lambda. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "kin_testutil.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/deriv.h"

static void test_strerror(void **state)
{
    (void)state;
    const char *unknown = kin_deriv_strerror(KIN_DERIV_ECOUNT);
    assert_string_equal(unknown, kin_deriv_strerror(-3));
    for (int c = 0; c < KIN_DERIV_ECOUNT; c++) {
        assert_true(strcmp(kin_deriv_strerror(c), unknown) != 0);
        for (int d = 0; d < c; d++)
            assert_true(strcmp(kin_deriv_strerror(c), kin_deriv_strerror(d)) != 0);
    }
}

static void test_errors(void **state)
{
    (void)state;
    double x[4] = {1, 2, 3, 5}, d[4], lam;
    assert_int_equal(kin_deriv_central(NULL, 4, 0.01, 0, d, d), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_central(x, 0, 0.01, 0, d, d), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_central(x, 4, 0.01, 0, NULL, NULL), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_central(x, 4, 0.0, 0, d, NULL), KIN_DERIV_ESTEP);
    assert_int_equal(kin_deriv_central(x, 4, NAN, 0, d, NULL), KIN_DERIV_ESTEP);
    assert_int_equal(kin_deriv_central(x, 4, 0.01, (kin_deriv_end_rule)5, d, NULL),
                     KIN_DERIV_EEND);
    kin_deriv_ws *ws = (kin_deriv_ws *)&ws;
    assert_int_equal(kin_deriv_ws_alloc(NULL, 4), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_ws_alloc(&ws, 0), KIN_DERIV_EINVAL);
    assert_null(ws);
    assert_int_equal(kin_deriv_ws_alloc(&ws, SIZE_MAX / 8), KIN_DERIV_ENOMEM);
    assert_null(ws);
    assert_int_equal(kin_deriv_ws_alloc(&ws, 3), KIN_DERIV_OK);
    assert_int_equal(kin_deriv_smoothing_spline(NULL, x, 3, 0.01, 1, d, d, d), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_smoothing_spline(ws, NULL, 3, 0.01, 1, d, d, d), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 0, 0.01, 1, d, d, d), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 4, 0.01, 1, d, d, d), KIN_DERIV_ESIZE);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 3, -0.01, 1, d, d, d), KIN_DERIV_ESTEP);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 3, 0.01, -1, d, d, d), KIN_DERIV_ELAMBDA);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 3, 0.01, INFINITY, d, d, d),
                     KIN_DERIV_ELAMBDA);
    kin_deriv_ws_free(ws);
    kin_deriv_ws_free(NULL);
    assert_int_equal(kin_deriv_spline_lambda(10, 200, NULL), KIN_DERIV_EINVAL);
    assert_int_equal(kin_deriv_spline_lambda(10, 0, &lam), KIN_DERIV_ESTEP);
    assert_int_equal(kin_deriv_spline_lambda(0, 200, &lam), KIN_DERIV_ELAMBDA);
    assert_int_equal(kin_deriv_spline_lambda(NAN, 200, &lam), KIN_DERIV_ELAMBDA);
}

/* Quadratics: every formula, ends included, is exact. */
static void test_central_quadratic(void **state)
{
    (void)state;
    const size_t n = 25;
    const double h = 1.0 / 240.0, a = 0.731, b = -2.385, c = 41.7;
    double x[25], d1[25], d2[25];
    for (size_t i = 0; i < n; i++) {
        double t = (double)i * h;
        x[i] = a + b * t + c * t * t;
    }
    assert_int_equal(kin_deriv_central(x, n, h, KIN_DERIV_END_ONE_SIDED, d1, d2), KIN_DERIV_OK);
    for (size_t i = 0; i < n; i++) {
        double t = (double)i * h;
        KT_NEAR(d1[i], b + 2.0 * c * t, 1e-9);
        KT_NEAR(d2[i], 2.0 * c, 1e-6 * 2.0 * c);
    }
}

/* Cubic x = k t^3: Eq. 89 errs by exactly h^2 f'''/6 = k h^2; Eq. 91 and the 4-point end
 * formula are exact. */
static void test_central_cubic(void **state)
{
    (void)state;
    const size_t n = 20;
    const double h = 0.01, k = 3.17, t0 = -0.073;
    double x[20], d1[20], d2[20];
    for (size_t i = 0; i < n; i++) {
        double t = t0 + (double)i * h;
        x[i] = k * t * t * t;
    }
    assert_int_equal(kin_deriv_central(x, n, h, KIN_DERIV_END_ONE_SIDED, d1, d2), KIN_DERIV_OK);
    for (size_t i = 0; i < n; i++) {
        double t = t0 + (double)i * h;
        KT_NEAR(d2[i], 6.0 * k * t, 1e-9);
        if (i > 0 && i + 1 < n)
            KT_NEAR(d1[i], 3.0 * k * t * t + k * h * h, 1e-12);
    }
    /* The one-sided 3-point d1 errs by -h^2 f'''/3 = -2 k h^2. */
    KT_NEAR(d1[0], 3.0 * k * t0 * t0 - 2.0 * k * h * h, 1e-12);
}

/* Sinusoid: the difference quotients are the derivatives times the exact factors
 * sin(w h)/(w h) and 2 (1 - cos(w h)) / (w h)^2. */
static void test_central_sinusoid(void **state)
{
    (void)state;
    const size_t n = 200;
    const double h = 1.0 / 200.0, A = 1.73, w = 2.0 * M_PI * 7.7, ph = 0.4;
    double *x = malloc(n * sizeof *x), *d1 = malloc(n * sizeof *d1), *d2 = malloc(n * sizeof *d2);
    assert_non_null(x);
    assert_non_null(d1);
    assert_non_null(d2);
    for (size_t i = 0; i < n; i++)
        x[i] = A * sin(w * (double)i * h + ph);
    assert_int_equal(kin_deriv_central(x, n, h, KIN_DERIV_END_NAN, d1, d2), KIN_DERIV_OK);
    assert_true(isnan(d1[0]) && isnan(d2[0]) && isnan(d1[n - 1]) && isnan(d2[n - 1]));
    double f1 = sin(w * h) / (w * h), f2 = 2.0 * (1.0 - cos(w * h)) / (w * h * w * h);
    for (size_t i = 1; i + 1 < n; i++) {
        double t = (double)i * h;
        KT_NEAR(d1[i], f1 * A * w * cos(w * t + ph), 1e-9);
        KT_NEAR(d2[i], -f2 * A * w * w * sin(w * t + ph), 1e-6);
    }
    free(x);
    free(d1);
    free(d2);
}

/* NaN splits runs; runs of 1, 2, 3 samples follow the documented rules. */
static void test_central_runs(void **state)
{
    (void)state;
    const double h = 0.5;
    /* runs: [0,5) quadratic, [6] alone, [8,10) pair, [11,14) triple */
    double x[14], d1[14], d2[14];
    for (size_t i = 0; i < 14; i++)
        x[i] = 0.2 * (double)i * (double)i + 1.0;
    x[5] = x[7] = x[10] = NAN;
    assert_int_equal(kin_deriv_central(x, 14, h, KIN_DERIV_END_ONE_SIDED, d1, d2), KIN_DERIV_OK);
    for (size_t i = 0; i < 5; i++) {
        KT_NEAR(d1[i], 0.4 * (double)i / h, 1e-12); /* x = 0.2 (t/h)^2 + 1 */
        KT_NEAR(d2[i], 0.4 / (h * h), 1e-12);
    }
    const size_t nanidx[] = {5, 6, 7, 10};
    for (size_t k = 0; k < 4; k++)
        assert_true(isnan(d1[nanidx[k]]) && isnan(d2[nanidx[k]]));
    KT_NEAR(d1[8], (x[9] - x[8]) / h, 1e-12);
    KT_NEAR(d1[9], (x[9] - x[8]) / h, 1e-12);
    assert_true(isnan(d2[8]) && isnan(d2[9]));
    for (size_t i = 11; i < 14; i++)
        KT_NEAR(d2[i], 0.4 / (h * h), 1e-12);
    /* d2 alone (d1 NULL) gives the same values. */
    double e2[14];
    assert_int_equal(kin_deriv_central(x, 14, h, KIN_DERIV_END_ONE_SIDED, NULL, e2), KIN_DERIV_OK);
    for (size_t i = 0; i < 14; i++)
        assert_true((isnan(e2[i]) && isnan(d2[i])) || e2[i] == d2[i]);
}

/* Dense second implementation: s = (I + lambda Q R^-1 Q^T)^-1 y, gamma = R^-1 Q^T s. */
static void dense_spline(const double *y, size_t n, double h, double lam, double *s, double *d1,
                         double *d2)
{
    size_t k = n - 2;
    gsl_matrix *Q = gsl_matrix_calloc(n, k), *R = gsl_matrix_calloc(k, k);
    gsl_matrix *M = gsl_matrix_alloc(n, n), *RiQt = gsl_matrix_alloc(k, n);
    gsl_permutation *pk = gsl_permutation_alloc(k), *pn = gsl_permutation_alloc(n);
    gsl_vector *col = gsl_vector_alloc(k), *yv = gsl_vector_alloc(n), *sv = gsl_vector_alloc(n);
    gsl_vector *g = gsl_vector_alloc(k), *qts = gsl_vector_alloc(k);
    for (size_t j = 0; j < k; j++) {
        gsl_matrix_set(Q, j, j, 1.0 / h);
        gsl_matrix_set(Q, j + 1, j, -2.0 / h);
        gsl_matrix_set(Q, j + 2, j, 1.0 / h);
        gsl_matrix_set(R, j, j, 2.0 * h / 3.0);
        if (j + 1 < k) {
            gsl_matrix_set(R, j, j + 1, h / 6.0);
            gsl_matrix_set(R, j + 1, j, h / 6.0);
        }
    }
    int sg;
    gsl_matrix *Rlu = gsl_matrix_alloc(k, k);
    gsl_matrix_memcpy(Rlu, R);
    assert_int_equal(gsl_linalg_LU_decomp(Rlu, pk, &sg), 0);
    for (size_t i = 0; i < n; i++) {
        gsl_vector_const_view qr = gsl_matrix_const_row(Q, i);
        gsl_vector_view out = gsl_matrix_column(RiQt, i);
        assert_int_equal(gsl_linalg_LU_solve(Rlu, pk, &qr.vector, &out.vector), 0);
    }
    gsl_matrix_set_identity(M);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) {
            double v = 0.0;
            for (size_t l = 0; l < k; l++)
                v += gsl_matrix_get(Q, i, l) * gsl_matrix_get(RiQt, l, j);
            gsl_matrix_set(M, i, j, gsl_matrix_get(M, i, j) + lam * v);
        }
    for (size_t i = 0; i < n; i++)
        gsl_vector_set(yv, i, y[i]);
    assert_int_equal(gsl_linalg_LU_decomp(M, pn, &sg), 0);
    assert_int_equal(gsl_linalg_LU_solve(M, pn, yv, sv), 0);
    for (size_t j = 0; j < k; j++) {
        double v = 0.0;
        for (size_t i = 0; i < n; i++)
            v += gsl_matrix_get(Q, i, j) * gsl_vector_get(sv, i);
        gsl_vector_set(qts, j, v);
    }
    assert_int_equal(gsl_linalg_LU_solve(Rlu, pk, qts, g), 0);
    double *gam = calloc(n, sizeof *gam);
    assert_non_null(gam);
    for (size_t j = 0; j < k; j++)
        gam[j + 1] = gsl_vector_get(g, j);
    for (size_t i = 0; i < n; i++) {
        s[i] = gsl_vector_get(sv, i);
        d2[i] = gam[i];
    }
    /* s'(t) of the cubic on [t_i, t_i+1] at its left end; the last knot from the left. */
    for (size_t i = 0; i + 1 < n; i++)
        d1[i] = (s[i + 1] - s[i]) / h - h * (2.0 * gam[i] + gam[i + 1]) / 6.0;
    d1[n - 1] = (s[n - 1] - s[n - 2]) / h + h * (gam[n - 2] + 2.0 * gam[n - 1]) / 6.0;
    free(gam);
    gsl_matrix_free(Q);
    gsl_matrix_free(R);
    gsl_matrix_free(Rlu);
    gsl_matrix_free(M);
    gsl_matrix_free(RiQt);
    gsl_permutation_free(pk);
    gsl_permutation_free(pn);
    gsl_vector_free(col);
    gsl_vector_free(yv);
    gsl_vector_free(sv);
    gsl_vector_free(g);
    gsl_vector_free(qts);
}

static void test_spline_vs_dense(void **state)
{
    (void)state;
    const size_t n = 37;
    const double h = 1.0 / 120.0;
    const double lams[] = {0.0, 1e-7, 3.3e-6, 2e-4};
    double y[37], s[37], d1[37], d2[37], es[37], e1[37], e2[37];
    for (size_t i = 0; i < n; i++)
        y[i] = sin(0.37 * (double)i) + 0.05 * cos(2.9 * (double)i) + 0.01 * (double)i;
    kin_deriv_ws *ws;
    assert_int_equal(kin_deriv_ws_alloc(&ws, 50), KIN_DERIV_OK);
    for (size_t t = 0; t < sizeof lams / sizeof lams[0]; t++) {
        assert_int_equal(kin_deriv_smoothing_spline(ws, y, n, h, lams[t], s, d1, d2), KIN_DERIV_OK);
        dense_spline(y, n, h, lams[t], es, e1, e2);
        double sc1 = 0.0, sc2 = 0.0;
        for (size_t i = 0; i < n; i++) {
            if (fabs(e1[i]) > sc1)
                sc1 = fabs(e1[i]);
            if (fabs(e2[i]) > sc2)
                sc2 = fabs(e2[i]);
        }
        for (size_t i = 0; i < n; i++) {
            KT_NEAR(s[i], es[i], 1e-10);
            KT_NEAR(d1[i], e1[i], 1e-9 * sc1);
            KT_NEAR(d2[i], e2[i], 1e-9 * sc2);
            if (lams[t] == 0.0)
                KT_NEAR(s[i], y[i], 1e-12); /* interpolation */
        }
        /* Only d1 requested: the same values (s is then computed internally). */
        double f1[37];
        assert_int_equal(kin_deriv_smoothing_spline(ws, y, n, h, lams[t], NULL, f1, NULL),
                         KIN_DERIV_OK);
        for (size_t i = 0; i < n; i++)
            assert_true(f1[i] == d1[i]);
    }
    kin_deriv_ws_free(ws);
}

/* A line is in the penalty's null space: reproduced for any lambda.  A large lambda tends
 * to the least-squares line of the data. */
static void test_spline_limits(void **state)
{
    (void)state;
    const size_t n = 60;
    const double h = 0.005;
    double y[60], s[60], d1[60], d2[60];
    kin_deriv_ws *ws;
    assert_int_equal(kin_deriv_ws_alloc(&ws, n), KIN_DERIV_OK);
    for (size_t i = 0; i < n; i++)
        y[i] = 2.385 - 1.61 * (double)i * h;
    assert_int_equal(kin_deriv_smoothing_spline(ws, y, n, h, 0.37, s, d1, d2), KIN_DERIV_OK);
    for (size_t i = 0; i < n; i++) {
        KT_NEAR(s[i], y[i], 1e-10);
        KT_NEAR(d1[i], -1.61, 1e-8);
        assert_true(fabs(d2[i]) < 1e-6);
    }
    double st = 0, sy = 0, stt = 0, sty = 0;
    for (size_t i = 0; i < n; i++) {
        double t = (double)i * h;
        y[i] = 0.3 + 4.0 * t * t + 0.02 * sin(17.0 * t);
        st += t;
        sy += y[i];
        stt += t * t;
        sty += t * y[i];
    }
    double slope = ((double)n * sty - st * sy) / ((double)n * stt - st * st);
    assert_int_equal(kin_deriv_smoothing_spline(ws, y, n, h, 1e6, s, d1, d2), KIN_DERIV_OK);
    for (size_t i = 0; i < n; i++)
        KT_NEAR(d1[i], slope, 1e-5 * fabs(slope));
    kin_deriv_ws_free(ws);
}

/* The lambda of kin_deriv_spline_lambda halves a sinusoid at the cutoff in the interior of a
 * long run (continuous limit, rate >> cutoff), and leaves a slow one nearly intact. */
static void test_spline_cutoff(void **state)
{
    (void)state;
    const size_t n = 2000;
    const double rate = 500.0, fc = 12.0, h = 1.0 / rate;
    double lam;
    assert_int_equal(kin_deriv_spline_lambda(fc, rate, &lam), KIN_DERIV_OK);
    double *y = malloc(n * sizeof *y), *s = malloc(n * sizeof *s);
    assert_non_null(y);
    assert_non_null(s);
    kin_deriv_ws *ws;
    assert_int_equal(kin_deriv_ws_alloc(&ws, n), KIN_DERIV_OK);
    const double freqs[] = {fc, 2.0};
    for (size_t t = 0; t < 2; t++) {
        double w = 2.0 * M_PI * freqs[t];
        for (size_t i = 0; i < n; i++)
            y[i] = sin(w * (double)i * h);
        assert_int_equal(kin_deriv_smoothing_spline(ws, y, n, h, lam, s, NULL, NULL), KIN_DERIV_OK);
        double num = 0, den = 0;
        for (size_t i = 500; i < 1500; i++) {
            num += s[i] * y[i];
            den += y[i] * y[i];
        }
        double gain = num / den, r = freqs[t] / fc;
        KT_NEAR(gain, 1.0 / (1.0 + r * r * r * r), 0.01);
    }
    free(y);
    free(s);
    kin_deriv_ws_free(ws);
}

/* NaN-aware spline: each run as if alone; a single sample gives NaN; a pair its line. */
static void test_spline_runs(void **state)
{
    (void)state;
    const double h = 0.01;
    double x[30], s[30], d1[30], d2[30], a[30], a1[30], a2[30];
    for (size_t i = 0; i < 30; i++)
        x[i] = cos(0.3 * (double)i) + 0.1 * (double)i;
    x[12] = NAN;
    x[14] = NAN; /* sample 13 alone */
    x[17] = NAN; /* 15-16 a pair */
    kin_deriv_ws *ws;
    assert_int_equal(kin_deriv_ws_alloc(&ws, 30), KIN_DERIV_OK);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 30, h, 1e-5, s, d1, d2), KIN_DERIV_OK);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x, 12, h, 1e-5, a, a1, a2), KIN_DERIV_OK);
    for (size_t i = 0; i < 12; i++)
        assert_true(s[i] == a[i] && d1[i] == a1[i] && d2[i] == a2[i]);
    assert_int_equal(kin_deriv_smoothing_spline(ws, x + 18, 12, h, 1e-5, a, a1, a2), KIN_DERIV_OK);
    for (size_t i = 0; i < 12; i++)
        assert_true(s[18 + i] == a[i] && d1[18 + i] == a1[i] && d2[18 + i] == a2[i]);
    const size_t nanidx[] = {12, 13, 14, 17};
    for (size_t k = 0; k < 4; k++)
        assert_true(isnan(s[nanidx[k]]) && isnan(d1[nanidx[k]]) && isnan(d2[nanidx[k]]));
    KT_NEAR(d1[15], (x[16] - x[15]) / h, 1e-9);
    KT_NEAR(d1[16], (x[16] - x[15]) / h, 1e-9);
    assert_true(d2[15] == 0.0 && s[16] == x[16]);
    kin_deriv_ws_free(ws);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_central_quadratic),
        cmocka_unit_test(test_central_cubic),
        cmocka_unit_test(test_central_sinusoid),
        cmocka_unit_test(test_central_runs),
        cmocka_unit_test(test_spline_vs_dense),
        cmocka_unit_test(test_spline_limits),
        cmocka_unit_test(test_spline_cutoff),
        cmocka_unit_test(test_spline_runs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
