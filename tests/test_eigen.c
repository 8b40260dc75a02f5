/* test_eigen.c - the cyclic Jacobi eigen-decomposition (stats/eigen.c) against GSL's
 * gsl_eigen_symmv (Householder tridiagonalisation and implicit QR, an independent
 * algorithm) on seeded random symmetric matrices, the closed form of a 2 x 2 matrix, and
 * the properties the callers rely on: A v = w v with orthonormal v, a stop at rtol, and the
 * descending sort moving the vectors along. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <gsl/gsl_eigen.h>
#include <math.h>
#include <string.h>

#include "stats/eigen.h"

#define NMAX 8

/* Deterministic values in [-1, 1) (a 64-bit LCG). */
static double next_u(uint64_t *s)
{
    *s = *s * 6364136223846793005u + 1442695040888963407u;
    return (double)(*s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

static void test_against_gsl(void **state)
{
    (void)state;
    uint64_t seed = 20261222;
    for (size_t n = 1; n <= NMAX; n++)
        for (int rep = 0; rep < 20; rep++) {
            double a[NMAX * NMAX], a0[NMAX * NMAX], w[NMAX], v[NMAX * NMAX];
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j <= i; j++)
                    a0[i * n + j] = a0[j * n + i] = next_u(&seed) * (rep % 3 == 0 ? 1e3 : 1.0);
            memcpy(a, a0, n * n * sizeof *a);
            stats_eigen_jacobi(n, a, w, v, 1e-30);
            stats_eigen_sort_desc(n, w, v);
            double scale = 0;
            for (size_t i = 0; i < n * n; i++)
                scale = fmax(scale, fabs(a0[i]));
            /* GSL on a copy */
            double g[NMAX * NMAX];
            memcpy(g, a0, n * n * sizeof *g);
            gsl_matrix_view gm = gsl_matrix_view_array(g, n, n);
            gsl_vector *ev = gsl_vector_alloc(n);
            gsl_matrix *evec = gsl_matrix_alloc(n, n);
            gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc(n);
            assert_int_equal(gsl_eigen_symmv(&gm.matrix, ev, evec, ws), 0);
            gsl_eigen_symmv_sort(ev, evec, GSL_EIGEN_SORT_VAL_DESC);
            for (size_t k = 0; k < n; k++) {
                assert_true(fabs(w[k] - gsl_vector_get(ev, k)) <= 1e-13 * scale * (double)n);
                if (k > 0)
                    assert_true(w[k] <= w[k - 1]);
            }
            gsl_eigen_symmv_free(ws);
            gsl_matrix_free(evec);
            gsl_vector_free(ev);
            /* A v_k = w_k v_k and V'V = I */
            for (size_t k = 0; k < n; k++)
                for (size_t i = 0; i < n; i++) {
                    double av = 0;
                    for (size_t j = 0; j < n; j++)
                        av += a0[i * n + j] * v[j * n + k];
                    assert_true(fabs(av - w[k] * v[i * n + k]) <= 1e-12 * scale * (double)n);
                }
            for (size_t k = 0; k < n; k++)
                for (size_t l = 0; l < n; l++) {
                    double d = 0;
                    for (size_t i = 0; i < n; i++)
                        d += v[i * n + k] * v[i * n + l];
                    assert_true(fabs(d - (k == l ? 1.0 : 0.0)) <= 1e-13 * (double)n);
                }
        }
}

static void test_closed_form(void **state)
{
    (void)state;
    /* [[2, 1], [1, 2]]: eigenvalues 3 and 1, vectors (1, 1)/sqrt 2 and (1, -1)/sqrt 2. */
    double a[4] = {2, 1, 1, 2}, w[2], v[4];
    stats_eigen_jacobi(2, a, w, v, 1e-30);
    stats_eigen_sort_desc(2, w, v);
    assert_true(fabs(w[0] - 3) < 1e-15 && fabs(w[1] - 1) < 1e-15);
    assert_true(fabs(fabs(v[0]) - M_SQRT1_2) < 1e-15 && fabs(v[0] - v[2]) < 1e-15);
    assert_true(fabs(v[1] + v[3]) < 1e-15);
    /* a diagonal matrix is left as it is, in its order, with V = I */
    double d[9] = {1, 0, 0, 0, 5, 0, 0, 0, -2}, wd[3], vd[9];
    stats_eigen_jacobi(3, d, wd, vd, 1e-30);
    assert_true(wd[0] == 1 && wd[1] == 5 && wd[2] == -2);
    for (size_t i = 0; i < 9; i++)
        assert_true(vd[i] == (i % 4 == 0 ? 1.0 : 0.0));
    stats_eigen_sort_desc(3, wd, vd);
    assert_true(wd[0] == 5 && wd[1] == 1 && wd[2] == -2);
    assert_true(vd[1] == 1 && vd[3] == 1 && vd[8] == 1);
    /* rtol = 1: no rotation at all (the off-diagonal part is below the whole) */
    double b[4] = {2, 1, 1, 2}, wb[2], vb[4];
    stats_eigen_jacobi(2, b, wb, vb, 1.0);
    assert_true(wb[0] == 2 && wb[1] == 2 && vb[0] == 1 && vb[1] == 0);
    /* n = 0 touches nothing */
    stats_eigen_jacobi(0, NULL, NULL, NULL, 1e-30);
    stats_eigen_sort_desc(0, NULL, NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_gsl),
        cmocka_unit_test(test_closed_form),
    };
    return cmocka_run_group_tests_name("eigen", tests, NULL, NULL);
}
