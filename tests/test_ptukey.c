/* test_ptukey.c - studentized range distribution (ptukey.c): closed forms for two means,
 * published table quantiles, R's ptukey values behind the emmeans Tukey p values and
 * qtukey behind the Tukey intervals in ../shared/data/stats, and the error paths.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <gsl/gsl_cdf.h>

#include "ddf_refmodel.h"
#include "stats/ptukey.h"

/* With two means Q = |Z1 - Z2| / s = sqrt 2 |T|, so P[Q <= q] = 2 F_T(q / sqrt 2) - 1. */
static void test_two_means(void **state)
{
    (void)state;
    const double qs[] = {0.05, 0.73, 1.9, 2.385, 3.3, 5.2, 8.8};
    const double dfs[] = {1.0, 2.0, 4.5, 24.0, 41.99998743, 254.01577, 6149.25, 2.5e5, INFINITY};
    for (size_t i = 0; i < sizeof qs / sizeof qs[0]; i++)
        for (size_t j = 0; j < sizeof dfs / sizeof dfs[0]; j++) {
            double p, u;
            assert_int_equal(stats_ptukey_cdf(qs[i], 2.0, dfs[j], &p), STATS_PTUKEY_OK);
            assert_int_equal(stats_ptukey_upper(qs[i], 2.0, dfs[j], &u), STATS_PTUKEY_OK);
            double x = qs[i] / M_SQRT2;
            double ex = isinf(dfs[j]) ? 1.0 - 2.0 * gsl_cdf_ugaussian_Q(x) : 1.0 - 2.0 * gsl_cdf_tdist_Q(x, dfs[j]);
            double tol = dfs[j] == 1.0 ? 1e-10 : 1e-12; /* Cauchy-tailed outer integral */
            if (fabs(p - ex) > tol)
                print_error("q %g df %g: %.17g vs %.17g\n", qs[i], dfs[j], p, ex);
            assert_true(fabs(p - ex) <= tol);
            assert_true(fabs(u - (1.0 - p)) < 1e-15);
        }
    double q;
    assert_int_equal(stats_ptukey_quantile(0.95, 2.0, 17.5, &q), STATS_PTUKEY_OK);
    assert_true(rm_rel(q, M_SQRT2 * gsl_cdf_tdist_Pinv(0.975, 17.5)) < 1e-9);
}

/* Published upper 5 % and 1 % points (Harter 1960 tables as reprinted in textbooks; three
 * decimals) and R's documented example value. */
static void test_tables(void **state)
{
    (void)state;
    const struct {
        double prob, k, df, q;
    } tab[] = {
        {0.95, 3, 10, 3.877}, {0.95, 4, 20, 3.958}, {0.95, 5, INFINITY, 3.858}, {0.95, 10, 60, 4.646},
        {0.99, 3, 10, 5.270}, {0.95, 2, 5, 3.635},        {0.95, 20, 120, 5.126},
    };
    for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++) {
        double q, p;
        assert_int_equal(stats_ptukey_quantile(tab[i].prob, tab[i].k, tab[i].df, &q), STATS_PTUKEY_OK);
        if (fabs(q - tab[i].q) > 6e-4)
            print_error("k %g df %g: %.6f vs table %.3f\n", tab[i].k, tab[i].df, q, tab[i].q);
        assert_true(fabs(q - tab[i].q) <= 6e-4);
        assert_int_equal(stats_ptukey_cdf(q, tab[i].k, tab[i].df, &p), STATS_PTUKEY_OK);
        assert_true(fabs(p - tab[i].prob) < 1e-12);
    }
    /* monotone in q, decreasing in the number of means */
    double a, b, c;
    assert_int_equal(stats_ptukey_cdf(3.1, 4, 12.5, &a), STATS_PTUKEY_OK);
    assert_int_equal(stats_ptukey_cdf(3.2, 4, 12.5, &b), STATS_PTUKEY_OK);
    assert_int_equal(stats_ptukey_cdf(3.1, 5, 12.5, &c), STATS_PTUKEY_OK);
    assert_true(a < b && c < a);
    assert_int_equal(stats_ptukey_cdf(0.0, 4, 12.5, &a), STATS_PTUKEY_OK);
    assert_int_equal(stats_ptukey_cdf(INFINITY, 4, 12.5, &b), STATS_PTUKEY_OK);
    assert_true(a == 0.0 && b == 1.0);
    assert_int_equal(stats_ptukey_quantile(0.0, 4, 12.5, &a), STATS_PTUKEY_OK);
    assert_true(a == 0.0);
}

/* Every pairwise_tukey row of the references: its p is R's ptukey(|t| sqrt 2, nmeans, df,
 * lower = FALSE), its interval half-width is qtukey(0.95, nmeans, df) / sqrt 2 * SE. */
static void test_references(void **state)
{
    (void)state;
    char buf[1024];
    TU_REQUIRE_SHARED(buf, "data/stats/sleepstudy.ref.json");
    const char *stems[] = {"cake", "ergostool", "orthodont", "sim_cohort_6335"};
    size_t rows = 0;
    double worst_p = 0.0, worst_q = 0.0;
    for (size_t f = 0; f < 4; f++) {
        char rel[128];
        snprintf(rel, sizeof rel, "data/stats/%s.ref.json", stems[f]);
        assert_true(tu_shared_path(buf, sizeof buf, rel));
        char *text = rm_slurp(buf);
        cJSON *root = cJSON_Parse(text);
        free(text);
        assert_non_null(root);
        const cJSON *m;
        cJSON_ArrayForEach(m, rm_get(root, "models"))
        {
            const cJSON *pw;
            cJSON_ArrayForEach(pw, rm_get(m, "pairwise"))
            {
                for (int meth = 0; meth < 2; meth++) {
                    const cJSON *blk = rm_get(pw, meth ? "kenward_roger" : "satterthwaite");
                    if (!blk || !cJSON_IsArray(rm_get(blk, "pairwise_tukey")))
                        continue;
                    double nmeans = cJSON_GetArraySize(rm_get(blk, "emmeans"));
                    const cJSON *r;
                    cJSON_ArrayForEach(r, rm_get(blk, "pairwise_tukey"))
                    {
                        double t = rm_num(r, "t_ratio"), df = rm_num(r, "df"), pref = rm_num(r, "p_value");
                        double p, q;
                        assert_int_equal(stats_ptukey_upper(fabs(t) * M_SQRT2, nmeans, df, &p), STATS_PTUKEY_OK);
                        assert_true(fabs(p - pref) < 1e-8);
                        /* Below 1e-10 R's own 1 - cdf is rounding noise (it gives 2.2e-12
                         * where the Bonferroni bound is 2e-19), so only absolute agreement. */
                        if (pref > 1e-10)
                            assert_true(rm_rel(p, pref) < 1e-5);
                        worst_p = fmax(worst_p, fabs(p - pref));
                        assert_int_equal(stats_ptukey_quantile(0.95, nmeans, df, &q), STATS_PTUKEY_OK);
                        double qref = (rm_num(r, "upper_CL") - rm_num(r, "estimate")) / rm_num(r, "SE") * M_SQRT2;
                        assert_true(rm_rel(q, qref) < 1e-7);
                        worst_q = fmax(worst_q, rm_rel(q, qref));
                        rows++;
                    }
                }
            }
        }
        cJSON_Delete(root);
    }
    fprintf(stderr, "ptukey: %zu reference rows, max |p - R| %.2e, max rel qtukey diff %.2e\n", rows, worst_p,
            worst_q);
    assert_true(rows >= 40);
}

static void test_errors(void **state)
{
    (void)state;
    for (int c = 0; c < STATS_PTUKEY_STATUS_COUNT; c++)
        assert_true(strcmp(stats_ptukey_strerror(c), "unknown status") != 0);
    assert_string_equal(stats_ptukey_strerror(-1), "unknown status");
    assert_string_equal(stats_ptukey_strerror(STATS_PTUKEY_STATUS_COUNT), "unknown status");
    double p;
    assert_int_equal(stats_ptukey_cdf(2.0, 1.5, 10.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_cdf(2.0, 3.0, 0.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_cdf(2.0, 3.0, NAN, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_cdf(NAN, 3.0, 10.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_cdf(2.0, INFINITY, 10.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_cdf(2.0, 3.0, 10.0, NULL), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_upper(2.0, 3.0, -1.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_upper(2.0, 3.0, 10.0, NULL), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_quantile(1.0, 3.0, 10.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_quantile(-0.1, 3.0, 10.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_quantile(0.5, 1.0, 10.0, &p), STATS_PTUKEY_E_DOMAIN);
    assert_int_equal(stats_ptukey_quantile(0.5, 3.0, 10.0, NULL), STATS_PTUKEY_E_DOMAIN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_means),
        cmocka_unit_test(test_tables),
        cmocka_unit_test(test_references),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
