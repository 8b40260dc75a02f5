/* test_rft1d.c - 1-D random field theory (src/stats/rft1d.c) against spm1d's published
 * values (the docstrings of spm1d/rft1d/distributions.py and prob.py, rft1d 0.2 / spm1d
 * 0.4), closed forms evaluated here with GSL, and simulated Gaussian fields.
 *
 * The closed forms are written out independently of the module: E[EC] = P[T > u] +
 * (Q - 1) / FWHM sqrt(4 ln 2) / (2 pi) (1 + u^2 / v)^(-(v - 1) / 2) and the Friston cluster
 * probability 1 - exp(-E[EC] exp(-(Gamma(3/2) rho1 / rho0)^2 k^2)). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>

#include "stats/rft1d.h"

/* One-tailed two-sample "t test with no random effect": closed form of E[EC]. */
static double ec_closed(double u, double v, double Q, double fwhm)
{
    double r0 = gsl_cdf_tdist_Q(u, v);
    double r1 = sqrt(4 * log(2.0)) / (2 * M_PI) * pow(1 + u * u / v, -(v - 1) / 2);
    return r0 + (Q - 1) / fwhm * r1;
}

static void test_spm1d_published(void **state)
{
    (void)state;
    double p, ec;
    /* rft1d.norm.sf(height, 101, FWHM) as the docstring prints it (3 or 4 digits). */
    stats_rft1d_field g = {.nodes = 101, .fwhm = 1.5, .df = INFINITY, .bonferroni = 0};
    assert_int_equal(stats_rft1d_sf(&g, 3, &p), STATS_RFT1D_OK);
    assert_true(fabs(p - 0.179) < 5e-4);
    g.bonferroni = 1;
    assert_int_equal(stats_rft1d_sf(&g, 3, &p), STATS_RFT1D_OK);
    assert_true(fabs(p - 0.136) < 5e-4);
    static const double fw[4] = {10, 100, 1000, 10000}, ref[4] = {0.31710, 0.05693, 0.02599, 0.02284};
    for (int i = 0; i < 4; i++) {
        g = (stats_rft1d_field){.nodes = 101, .fwhm = fw[i], .df = INFINITY};
        assert_int_equal(stats_rft1d_sf(&g, 2, &p), STATS_RFT1D_OK);
        assert_true(fabs(p - ref[i]) < 5e-6);
    }
    /* RFTCalculator('T', (1, 8), 101, 15.0).expected.number_of_upcrossings(1.0) = 1.343, (4.5) = 0.0223. */
    stats_rft1d_field t = {.nodes = 101, .fwhm = 15, .df = 8};
    assert_int_equal(stats_rft1d_expected_ec(&t, 1.0, &ec), STATS_RFT1D_OK);
    assert_true(fabs(ec - 1.343) < 5e-4);
    assert_int_equal(stats_rft1d_expected_ec(&t, 4.5, &ec), STATS_RFT1D_OK);
    assert_true(fabs(ec - 0.0223) < 1e-4); /* printed to three digits: 0.02235 */
}

static void test_closed_forms(void **state)
{
    (void)state;
    /* 12 pitchers, one curve each per group: a two-sample t field with 22 df. */
    const double v = 22, Q = 101, fwhm = 13.7;
    stats_rft1d_field f = {.nodes = 101, .fwhm = fwhm, .df = v, .bonferroni = 1};
    double ec;
    for (double u = 0.5; u < 5; u += 0.61) {
        assert_int_equal(stats_rft1d_expected_ec(&f, u, &ec), STATS_RFT1D_OK);
        assert_true(fabs(ec - ec_closed(u, v, Q, fwhm)) < 1e-12 * fmax(1, ec));
    }
    /* Threshold: 1 - exp(-E[EC](u)) = alpha, one- and two-tailed. */
    double u;
    assert_int_equal(stats_rft1d_isf(&f, 0.05, &u), STATS_RFT1D_OK);
    assert_true(fabs(1 - exp(-ec_closed(u, v, Q, fwhm)) - 0.05) < 1e-10);
    assert_true(u > gsl_cdf_tdist_Qinv(0.05, v) && u < gsl_cdf_tdist_Qinv(0.05 / 101, v));
    double u2;
    assert_int_equal(stats_rft1d_isf(&f, 0.025, &u2), STATS_RFT1D_OK);
    assert_true(fabs(1 - exp(-ec_closed(u2, v, Q, fwhm)) - 0.025) < 1e-10);
    assert_true(u2 > u);
    /* Cluster p of a cluster 8.3 nodes wide at the threshold. */
    double k = 8.3 / fwhm, p;
    assert_int_equal(stats_rft1d_p_cluster(&f, k, u, &p), STATS_RFT1D_OK);
    double r0 = gsl_cdf_tdist_Q(u, v), r1 = sqrt(4 * log(2.0)) / (2 * M_PI) * pow(1 + u * u / v, -(v - 1) / 2);
    double beta = pow(tgamma(1.5) * r1 / r0, 2);
    double ref = 1 - exp(-ec_closed(u, v, Q, fwhm) * exp(-beta * k * k));
    assert_true(fabs(p - ref) < 1e-12);
    assert_true(p < 0.05);
    /* Wider clusters are rarer. */
    double p2;
    assert_int_equal(stats_rft1d_p_cluster(&f, 2 * k, u, &p2), STATS_RFT1D_OK);
    assert_true(p2 < p);
    /* A very rough field: Bonferroni's bound replaces the RFT probability. */
    stats_rft1d_field rough = {.nodes = 101, .fwhm = 1.1, .df = v, .bonferroni = 1};
    assert_int_equal(stats_rft1d_sf(&rough, 3.5, &p), STATS_RFT1D_OK);
    assert_true(fabs(p - 101 * gsl_cdf_tdist_Q(3.5, v)) < 1e-14);
}

/* spm1d's FWHM estimator written out for 2 curves of 5 nodes. */
static void test_fwhm_closed(void **state)
{
    (void)state;
    const double r[10] = {0.3, 0.71, 0.9, 0.4, -0.2, -0.5, -0.1, 0.35, 0.8, 0.6};
    double sum = 0;
    for (int q = 0; q < 5; q++) {
        double ssq = 0, dsq = 0;
        for (int j = 0; j < 2; j++) {
            const double *c = r + 5 * j;
            double d = q == 0 ? c[1] - c[0] : q == 4 ? c[4] - c[3] : (c[q + 1] - c[q - 1]) / 2;
            ssq += c[q] * c[q];
            dsq += d * d;
        }
        sum += sqrt(dsq / ssq / (4 * log(2.0)));
    }
    double w;
    assert_int_equal(stats_rft1d_fwhm(r, 2, 5, &w), STATS_RFT1D_OK);
    assert_true(fabs(w - 5 / sum) < 1e-12);
    double flat[6] = {0};
    assert_int_equal(stats_rft1d_fwhm(flat, 2, 3, &w), STATS_RFT1D_E_ARG);
}

/* Smooth Gaussian noise as rft1d.randn1d makes it: white noise convolved with a Gaussian
 * kernel of SD FWHM / sqrt(8 ln 2), scaled to unit variance, padded against edge effects. */
static uint64_t rs = 77;
static double unif(void)
{
    uint64_t z = (rs += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void) { return sqrt(-2 * log(unif())) * cos(2 * M_PI * unif()); }

static void smooth_field(double *out, size_t Q, double fwhm)
{
    double sd = fwhm / sqrt(8 * log(2.0));
    size_t pad = (size_t)ceil(4 * sd), m = Q + 2 * pad;
    double *w = malloc(m * sizeof *w), *kern = malloc((2 * pad + 1) * sizeof *kern), ss = 0;
    assert_non_null(w);
    assert_non_null(kern);
    for (size_t i = 0; i < m; i++)
        w[i] = gauss();
    for (size_t i = 0; i <= 2 * pad; i++) {
        double x = (double)i - (double)pad;
        kern[i] = exp(-0.5 * x * x / (sd * sd));
        ss += kern[i] * kern[i];
    }
    for (size_t q = 0; q < Q; q++) {
        double s = 0;
        for (size_t i = 0; i <= 2 * pad; i++)
            s += kern[i] * w[q + i];
        out[q] = s / sqrt(ss);
    }
    free(w);
    free(kern);
}

/* The estimator is about unbiased (spm1d's claim) and the field-maximum probability holds:
 * of 2,000 Gaussian fields with FWHM 12, 5 % +/- 1.5 % exceed the alpha = 0.05 threshold. */
static void test_simulated_fields(void **state)
{
    (void)state;
    const size_t Q = 101, J = 10, nsim = 2000;
    double *y = malloc(J * Q * sizeof *y);
    assert_non_null(y);
    stats_rft1d_field g = {.nodes = Q, .fwhm = 12, .df = INFINITY};
    double u, wsum = 0;
    assert_int_equal(stats_rft1d_isf(&g, 0.05, &u), STATS_RFT1D_OK);
    size_t hits = 0;
    for (size_t s = 0; s < nsim; s++) {
        for (size_t j = 0; j < J; j++)
            smooth_field(y + j * Q, Q, 12);
        double mx = -INFINITY, w;
        for (size_t q = 0; q < Q; q++)
            mx = fmax(mx, y[q]);
        hits += mx > u;
        assert_int_equal(stats_rft1d_fwhm(y, J, Q, &w), STATS_RFT1D_OK);
        wsum += w;
    }
    free(y);
    double rate = (double)hits / (double)nsim, wmean = wsum / (double)nsim;
    print_message("Gaussian fields FWHM 12: false-positive rate %.4f, mean FWHM estimate %.3f\n", rate, wmean);
    assert_true(fabs(rate - 0.05) < 0.015);
    assert_true(fabs(wmean - 12) < 0.6);
}

static void test_clusters(void **state)
{
    (void)state;
    /* Above 2 between nodes 1 and 3 (crossings at 0.5 and 3.25), below -2 at the end. */
    const double z[8] = {1.0, 3.0, 4.0, 2.5, 0.5, -1.0, -2.5, -3.0};
    stats_rft1d_cluster c[4];
    size_t n;
    assert_int_equal(stats_rft1d_clusters(z, 8, 2.0, 1, c, 4, &n), STATS_RFT1D_OK);
    assert_int_equal(n, 2);
    assert_true(fabs(c[0].start - 0.5) < 1e-15 && fabs(c[0].end - 3.25) < 1e-15);
    assert_true(fabs(c[0].extent - 2.75) < 1e-15 && c[0].height == 2.0 && c[0].sign == 1);
    assert_true(fabs(c[1].start - (5 + 1.0 / 1.5)) < 1e-14 && c[1].end == 7 && c[1].sign == -1);
    assert_int_equal(stats_rft1d_clusters(z, 8, 2.0, 0, c, 4, &n), STATS_RFT1D_OK);
    assert_int_equal(n, 1);
    /* An edge cluster not interpolated on either side keeps its lowest height. */
    const double e[3] = {5.0, 4.0, 3.5};
    assert_int_equal(stats_rft1d_clusters(e, 3, 2.0, 0, c, 4, &n), STATS_RFT1D_OK);
    assert_true(n == 1 && c[0].start == 0 && c[0].end == 2 && c[0].height == 3.5);
}

static void test_errors(void **state)
{
    (void)state;
    stats_rft1d_field f = {.nodes = 1, .fwhm = 10, .df = 5};
    double x;
    assert_int_equal(stats_rft1d_sf(&f, 1, &x), STATS_RFT1D_E_ARG);
    f.nodes = 101;
    f.df = 0;
    assert_int_equal(stats_rft1d_sf(&f, 1, &x), STATS_RFT1D_E_ARG);
    f.df = 5;
    f.fwhm = 0;
    assert_int_equal(stats_rft1d_isf(&f, 0.05, &x), STATS_RFT1D_E_ARG);
    f.fwhm = 10;
    assert_int_equal(stats_rft1d_isf(&f, 1.5, &x), STATS_RFT1D_E_ARG);
    assert_int_equal(stats_rft1d_p_cluster(&f, -1, 2, &x), STATS_RFT1D_E_ARG);
    assert_int_equal(stats_rft1d_fwhm(NULL, 1, 5, &x), STATS_RFT1D_E_ARG);
    for (int s = 0; s < STATS_RFT1D_STATUS_COUNT; s++)
        assert_true(strlen(stats_rft1d_strerror(s)) > 1);
    assert_string_equal(stats_rft1d_strerror(99), "unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spm1d_published), cmocka_unit_test(test_closed_forms),
        cmocka_unit_test(test_fwhm_closed),     cmocka_unit_test(test_simulated_fields),
        cmocka_unit_test(test_clusters),        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
