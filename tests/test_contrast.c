/* test_contrast.c - emmeans and pairwise contrasts (contrast.c) against the `pairwise`
 * blocks (Satterthwaite and Kenward-Roger, unadjusted and Tukey) of every record in
 * ../shared/data/stats that has one, plus closed forms and the error paths.
 *
 * The reference grid rows are built here from each block's reference_grid_levels (numeric
 * covariates at the values listed there, the factor at each level); df come from ddf.c
 * over the dense test-side model of ddf_refmodel.h.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "ddf_refmodel.h"
#include "stats/contrast.h"
#include "stats/ddf.h"
#include "stats/ptukey.h"

typedef struct rec_id {
    const char *stem, *id;
} rec_id;

static rec_id records[] = {
    {"cake", "cake_add_REML"},        {"cake", "cake_add_ML"},          {"cake", "cake_int_REML"},
    {"cake", "cake_int_ML"},          {"ergostool", "ergo_REML"},       {"ergostool", "ergo_ML"},
    {"orthodont", "orth_int_REML"},   {"orthodont", "orth_int_ML"},     {"orthodont", "orth_slope_REML"},
    {"orthodont", "orth_slope_ML"},   {"sim_cohort_6335", "sim_main_REML"}, {"sim_cohort_6335", "sim_main_ML"},
};

static int fails;

static void check(const char *id, const char *what, const char *label, double got, double ref, double tol, int rel)
{
    double d = rel ? rm_rel(got, ref) : fabs(got - ref);
    if (!(d <= tol)) {
        print_error("%s %s %s: %.17g vs reference %.17g (%s %.3g > %.3g)\n", id, label, what, got, ref,
                    rel ? "rel" : "abs", d, tol);
        fails++;
    }
}

static void compare_rows(const char *id, const cJSON *arr, const stats_contrast_set *cs, int which, double dftol)
{
    size_t k = 0;
    const cJSON *r;
    cJSON_ArrayForEach(r, arr)
    {
        const stats_contrast_row *row = which == 0 ? stats_contrast_emmean(cs, k) : which == 1 ? stats_contrast_pair(cs, k)
                                                                                   : stats_contrast_pair_tukey(cs, k);
        assert_non_null(row);
        const char *lab = rm_get(r, which == 0 ? "level" : "contrast")->valuestring;
        assert_string_equal(row->label, lab);
        double est = rm_num(r, which == 0 ? "emmean" : "estimate");
        check(id, "estimate", lab, row->estimate, est, 1e-9 * fmax(1.0, fabs(est)) + 1e-9 * row->se, 0);
        check(id, "SE", lab, row->se, rm_num(r, "SE"), 1e-6, 1);
        check(id, "df", lab, row->df, rm_num(r, "df"), dftol, 1);
        check(id, "t", lab, row->t, rm_num(r, "t_ratio"), 1e-6, 1);
        check(id, "p", lab, row->p, rm_num(r, "p_value"), 1e-6, 0);
        /* CI ends: their error is the SE times the error of the quantile (R's qtukey stops
         * its secant search at 1e-4 between iterates). */
        check(id, "lower_CL", lab, row->lower, rm_num(r, "lower_CL"), 1e-6 * row->se, 0);
        check(id, "upper_CL", lab, row->upper, rm_num(r, "upper_CL"), 1e-6 * row->se, 0);
        k++;
    }
    assert_int_equal(k, which == 0 ? stats_contrast_nlevels(cs) : stats_contrast_npairs(cs));
}

/* Reference grid rows from the block's reference_grid_levels. */
static double *make_grid(const refmodel *m, const cJSON *blk, const char **factor, size_t *nl, const char ***names)
{
    const char *spec = rm_get(blk, "spec")->valuestring; /* "~Type" */
    *factor = spec + 1;
    assert_int_equal(cJSON_GetArraySize(rm_get(blk, "averaged_over")), 0);
    const cJSON *rg = rm_get(blk, "reference_grid_levels");
    const cJSON *lv = rm_get(rg, *factor);
    *nl = (size_t)cJSON_GetArraySize(lv);
    *names = malloc(*nl * sizeof **names);
    double *grid = malloc(*nl * m->p * sizeof *grid);
    for (size_t i = 0; i < *nl; i++) {
        const char *level = cJSON_GetArrayItem(lv, (int)i)->valuestring;
        (*names)[i] = level;
        for (size_t j = 0; j < m->p; j++) {
            char tmp[256];
            snprintf(tmp, sizeof tmp, "%s", m->coef_names[j]);
            double v = 1.0;
            char *save = NULL;
            for (char *part = strtok_r(tmp, ":", &save); part; part = strtok_r(NULL, ":", &save)) {
                if (strcmp(part, "(Intercept)") == 0)
                    continue;
                const cJSON *num = rm_get(rg, part);
                if (num && !rm_is_factor(m, part)) {
                    v *= cJSON_GetArrayItem(num, 0)->valuedouble;
                    continue;
                }
                size_t fl = strlen(*factor);
                assert_true(strncmp(part, *factor, fl) == 0);
                v *= strcmp(part + fl, level) == 0 ? 1.0 : 0.0;
            }
            grid[i * m->p + j] = v;
        }
    }
    return grid;
}

static void test_record(void **state)
{
    const rec_id *r = *state;
    const char *id = r->id;
    char buf[1024];
    TU_REQUIRE_SHARED(buf, "data/stats/sleepstudy.ref.json");
    refmodel m;
    if (rm_load(&m, r->stem, r->id)) {
        print_error("%s: could not load the record\n", id);
        fail();
    }
    fails = 0;
    stats_ddf_model dm = rm_model(&m);
    stats_ddf_satt *s = NULL;
    stats_ddf_kr *k = NULL;
    assert_int_equal(stats_ddf_satt_alloc(&dm, &s), STATS_DDF_OK);
    if (m.reml)
        assert_int_equal(stats_ddf_kr_alloc(&dm, &k), STATS_DDF_OK);
    const cJSON *pw;
    int blocks = 0;
    cJSON_ArrayForEach(pw, rm_get(m.rec, "pairwise"))
    {
        for (int method = 0; method < 2; method++) {
            const cJSON *blk = rm_get(pw, method == 0 ? "satterthwaite" : "kenward_roger");
            if (method == 1 && !m.reml) {
                assert_true(blk == NULL || cJSON_IsNull(blk) || !cJSON_IsArray(rm_get(blk, "emmeans")) ||
                            cJSON_GetArraySize(rm_get(blk, "emmeans")) == 0);
                continue;
            }
            assert_non_null(blk);
            const char *factor, **names;
            size_t nl;
            double *grid = make_grid(&m, blk, &factor, &nl, &names);
            stats_contrast_input in = {nl,         m.p, grid, names, m.beta, method == 0 ? m.vcov : stats_ddf_kr_vcov_adj(k),
                                 method == 0 ? stats_ddf_satt_df : stats_ddf_kr_df, method == 0 ? (void *)s : (void *)k, 0.95,
                                 STATS_CONTRAST_ADJUST_TUKEY};
            stats_contrast_set *cs = NULL;
            assert_int_equal(stats_contrast_compute(&in, &cs), STATS_CONTRAST_OK);
            double dftol = method == 0 ? 1e-5 : 1e-6;
            compare_rows(id, rm_get(blk, "emmeans"), cs, 0, dftol);
            compare_rows(id, rm_get(blk, "pairwise_unadjusted"), cs, 1, dftol);
            compare_rows(id, rm_get(blk, "pairwise_tukey"), cs, 2, dftol);
            stats_contrast_set_free(cs);
            free(grid);
            free(names);
            blocks++;
        }
    }
    assert_true(blocks >= 1);
    stats_ddf_satt_free(s);
    stats_ddf_kr_free(k);
    rm_free(&m);
    assert_int_equal(fails, 0);
}

static int bad_df(void *ctx, const double *l, double *df)
{
    (void)l;
    *df = *(const double *)ctx;
    return *df == 2.385 ? 9 : 0; /* 2.385 signals a failing callback */
}

static void test_closed_forms(void **state)
{
    (void)state;
    /* Two levels, cell-means coding: emmeans are the betas, the contrast their difference. */
    double grid[4] = {1, 0, 0, 1}, beta[2] = {12.5, 9.1}, vcov[4] = {0.64, 0.1, 0.1, 0.81}, df = 17.25;
    const char *names[2] = {"FF", "CU"};
    stats_contrast_input in = {2, 2, grid, names, beta, vcov, stats_contrast_fixed_df, &df, 0.95, STATS_CONTRAST_ADJUST_TUKEY};
    stats_contrast_set *cs = NULL;
    assert_int_equal(stats_contrast_compute(&in, &cs), STATS_CONTRAST_OK);
    assert_int_equal(stats_contrast_nlevels(cs), 2);
    assert_int_equal(stats_contrast_npairs(cs), 1);
    const stats_contrast_row *e0 = stats_contrast_emmean(cs, 0), *pr = stats_contrast_pair(cs, 0), *tk = stats_contrast_pair_tukey(cs, 0);
    assert_string_equal(e0->label, "FF");
    assert_string_equal(pr->label, "FF - CU");
    assert_true(e0->estimate == 12.5 && fabs(e0->se - 0.8) < 1e-15 && e0->df == 17.25);
    double se = sqrt(0.64 + 0.81 - 0.2), t = 3.4 / se;
    assert_true(fabs(pr->estimate - 3.4) < 1e-14 && rm_rel(pr->se, se) < 1e-15 && rm_rel(pr->t, t) < 1e-14);
    assert_true(rm_rel(pr->p, stats_ddf_pvalue_t(t, 17.25)) < 1e-15);
    double q = stats_ddf_qt(0.975, 17.25);
    assert_true(fabs(pr->lower - (3.4 - q * se)) < 1e-12 && fabs(pr->upper - (3.4 + q * se)) < 1e-12);
    /* With two means the Tukey adjustment is no adjustment: Q = sqrt 2 |T|. */
    assert_true(fabs(tk->p - pr->p) < 1e-11);
    assert_true(fabs(tk->lower - pr->lower) < 1e-9 && fabs(tk->upper - pr->upper) < 1e-9);
    assert_null(stats_contrast_emmean(cs, 2));
    assert_null(stats_contrast_pair(cs, 1));
    assert_null(stats_contrast_pair_tukey(cs, 1));
    stats_contrast_set_free(cs);
    stats_contrast_set_free(NULL);
    assert_int_equal(stats_contrast_nlevels(NULL), 0);
    assert_int_equal(stats_contrast_npairs(NULL), 0);

    /* Three levels: three pairs in emmeans order, and Tukey p above the unadjusted one. */
    double g3[9] = {1, 0, 0, 1, 1, 0, 1, 0, 1}, b3[3] = {30.1, -1.4, 2.2};
    double v3[9] = {0.5, -0.2, -0.2, -0.2, 0.4, 0.2, -0.2, 0.2, 0.4};
    const char *n3[3] = {"A", "B", "C"};
    stats_contrast_input in3 = {3, 3, g3, n3, b3, v3, stats_contrast_fixed_df, &df, 0.9, STATS_CONTRAST_ADJUST_TUKEY};
    assert_int_equal(stats_contrast_compute(&in3, &cs), STATS_CONTRAST_OK);
    assert_string_equal(stats_contrast_pair(cs, 0)->label, "A - B");
    assert_string_equal(stats_contrast_pair(cs, 1)->label, "A - C");
    assert_string_equal(stats_contrast_pair(cs, 2)->label, "B - C");
    assert_true(fabs(stats_contrast_pair(cs, 2)->estimate - (-3.6)) < 1e-13); /* (b1) - (b2) */
    for (size_t k = 0; k < 3; k++) {
        const stats_contrast_row *u = stats_contrast_pair(cs, k), *a = stats_contrast_pair_tukey(cs, k);
        double pt;
        assert_int_equal(stats_ptukey_upper(fabs(u->t) * M_SQRT2, 3.0, df, &pt), STATS_PTUKEY_OK);
        assert_true(a->p > u->p && fabs(a->p - pt) < 1e-15);
        assert_true(a->upper - a->lower > u->upper - u->lower);
    }
    stats_contrast_set_free(cs);
}

static void test_errors(void **state)
{
    (void)state;
    for (int c = 0; c < STATS_CONTRAST_STATUS_COUNT; c++)
        assert_true(strcmp(stats_contrast_strerror(c), "unknown status") != 0);
    assert_string_equal(stats_contrast_strerror(-1), "unknown status");
    assert_string_equal(stats_contrast_strerror(STATS_CONTRAST_STATUS_COUNT), "unknown status");
    double grid[4] = {1, 0, 0, 1}, beta[2] = {12.5, 9.1}, vcov[4] = {0.64, 0.1, 0.1, 0.81}, df = 17.25;
    const char *names[2] = {"FF", "CU"};
    stats_contrast_input in = {2, 2, grid, names, beta, vcov, stats_contrast_fixed_df, &df, 0.95, STATS_CONTRAST_ADJUST_TUKEY};
    stats_contrast_set *cs = (stats_contrast_set *)&df; /* must be reset to NULL on failure */
    assert_int_equal(stats_contrast_compute(NULL, &cs), STATS_CONTRAST_E_ARG);
    assert_null(cs);
    assert_int_equal(stats_contrast_compute(&in, NULL), STATS_CONTRAST_E_ARG);
    stats_contrast_input b = in;
    b.nlevels = 1;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_ARG);
    b = in;
    b.conf_level = 1.0;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_ARG);
    b = in;
    b.df = NULL;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_ARG);
    double gnan[4] = {1, NAN, 0, 1};
    b = in;
    b.grid = gnan;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_ARG);
    const char *n1[2] = {"FF", NULL};
    b = in;
    b.levels = n1;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_ARG);
    double fail_df = 2.385, neg_df = -3.0;
    b = in;
    b.df = bad_df;
    b.df_ctx = &fail_df;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_DF);
    b.df_ctx = &neg_df;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_DF);
    double gsame[4] = {1, 0, 1, 0}; /* identical rows: the contrast has no variance */
    b = in;
    b.grid = gsame;
    assert_int_equal(stats_contrast_compute(&b, &cs), STATS_CONTRAST_E_SINGULAR);
    assert_null(cs);
    double out;
    assert_int_equal(stats_contrast_fixed_df(NULL, grid, &out), STATS_CONTRAST_E_ARG);
}

int main(void)
{
    struct CMUnitTest tests[sizeof records / sizeof records[0] + 2];
    size_t nt = 0;
    for (size_t i = 0; i < sizeof records / sizeof records[0]; i++) {
        struct CMUnitTest t = cmocka_unit_test_prestate(test_record, &records[i]);
        t.name = records[i].id;
        tests[nt++] = t;
    }
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_closed_forms);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_errors);
    return _cmocka_run_group_tests("contrast", tests, nt, NULL, NULL);
}
