/* test_design.c - model matrices: R's coding rules and column names, lme4's term order and
 * grouping-factor levels, the emmeans reference grid (against emmeans' own emmeans and
 * SEs in the fixtures), and every error path of design.c.
 *
 * Expected names and matrices are what R's model.matrix gives for the same formulas;
 * expected emmeans are emmeans' values in ../shared/data/stats. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "stats/design.h"
#include "stats_fixture.h"
#include "testutil.h"

static stats_design *build_ok(const char *text, const stats_design_frame *fr)
{
    stats_formula *f;
    stats_formula_error fe;
    assert_int_equal(stats_formula_parse(text, &f, &fe), 0);
    stats_design *d = NULL;
    stats_design_error de;
    int rc = stats_design_build(f, fr, &d, &de);
    if (rc) fprintf(stderr, "'%s': %s: %s\n", text, stats_design_strerror(rc), de.msg);
    assert_int_equal(rc, 0);
    stats_formula_free(f);
    return d;
}

static int build_err(const char *text, const stats_design_frame *fr, char *msg, size_t len)
{
    stats_formula *f;
    assert_int_equal(stats_formula_parse(text, &f, NULL), 0);
    stats_design *d = (stats_design *)f;
    stats_design_error de;
    int rc = stats_design_build(f, fr, &d, &de);
    assert_null(d);
    snprintf(msg, len, "%s", de.msg);
    stats_formula_free(f);
    return rc;
}

static void names_str(const stats_design *d, char *buf, size_t len)
{
    buf[0] = 0;
    for (size_t j = 0; j < stats_design_p(d); j++) {
        if (j) strncat(buf, ",", len - strlen(buf) - 1);
        strncat(buf, stats_design_colname(d, j), len - strlen(buf) - 1);
    }
}

/* A small frame: two factors, two numerics, a grouping factor. */
static const char *F1[12] = {"b", "a", "c", "a", "b", "c", "a", "b", "c", "a", "b", "c"};
static const char *F2[12] = {"u", "v", "u", "v", "u", "v", "v", "u", "v", "u", "v", "u"};
static const double X1[12] = {0.5, 1.25, 2.0, 2.75, 3.5, 4.25, 5.0, 5.75, 6.5, 7.25, 8.0, 8.75};
static const double D1[12] = {10, 2, 2.5, 10, 2, 2.5, 10, 2, 2.5, 10, 2, 2.5};
static const double Y[12] = {3.2, 4.1, 5.3, 4.4, 6.1, 5.0, 7.9, 6.2, 8.8, 7.1, 9.4, 8.3};
static const char *G[12] = {"g1", "g1", "g1", "g2", "g2", "g2", "g3", "g3", "g3", "g4", "g4", "g4"};

static stats_design_frame small_frame(stats_design_column *cols)
{
    cols[0] = (stats_design_column){"f1", STATS_DESIGN_TEXT, NULL, F1, NULL, 0};
    cols[1] = (stats_design_column){"f2", STATS_DESIGN_TEXT, NULL, F2, NULL, 0};
    cols[2] = (stats_design_column){"x", STATS_DESIGN_NUMERIC, X1, NULL, NULL, 0};
    cols[3] = (stats_design_column){"d", STATS_DESIGN_NUMERIC, D1, NULL, NULL, 0};
    cols[4] = (stats_design_column){"y", STATS_DESIGN_NUMERIC, Y, NULL, NULL, 0};
    cols[5] = (stats_design_column){"g", STATS_DESIGN_TEXT, NULL, G, NULL, 0};
    return (stats_design_frame){12, 6, cols};
}

static void test_coding(void **state)
{
    (void)state;
    stats_design_column cols[6];
    stats_design_frame fr = small_frame(cols);
    struct { const char *f, *names; } cases[] = {
        {"y ~ f1", "(Intercept),f1b,f1c"},
        {"y ~ 0 + f1", "f1a,f1b,f1c"},
        {"y ~ 0 + f1 + f2", "f1a,f1b,f1c,f2v"},
        {"y ~ x + f1:x", "(Intercept),x,x:f1b,x:f1c"},
        {"y ~ x:f1", "(Intercept),x:f1a,x:f1b,x:f1c"},
        {"y ~ f1 * f2", "(Intercept),f1b,f1c,f2v,f1b:f2v,f1c:f2v"},
        {"y ~ f1 * x", "(Intercept),f1b,f1c,x,f1b:x,f1c:x"},
        {"y ~ f1 + f1:f2", "(Intercept),f1b,f1c,f1a:f2v,f1b:f2v,f1c:f2v"},
        {"y ~ factor(d) + I(x/10)", "(Intercept),factor(d)2.5,factor(d)10,I(x/10)"},
        {"y ~ 0 + I(x - 1)", "I(x - 1)"},
    };
    char buf[256];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        stats_design *d = build_ok(cases[i].f, &fr);
        names_str(d, buf, sizeof buf);
        if (strcmp(buf, cases[i].names) != 0) fprintf(stderr, "'%s' -> %s\n", cases[i].f, buf);
        assert_string_equal(buf, cases[i].names);
        stats_design_free(d);
    }
    /* Values: row 0 is f1 = b, f2 = u, x = 0.5; row 1 is f1 = a, f2 = v, x = 1.25. */
    stats_design *d = build_ok("y ~ f1 * x + f1:f2", &fr);
    names_str(d, buf, sizeof buf);
    assert_string_equal(buf, "(Intercept),f1b,f1c,x,f1b:x,f1c:x,f1a:f2v,f1b:f2v,f1c:f2v");
    const double r0[9] = {1, 1, 0, 0.5, 0.5, 0, 0, 0, 0};
    const double r1[9] = {1, 0, 0, 1.25, 0, 0, 1, 0, 0};
    const double *X = stats_design_X(d);
    assert_int_equal(stats_design_p(d), 9);
    for (size_t j = 0; j < 9; j++) {
        assert_true(X[j] == r0[j]);
        assert_true(X[9 + j] == r1[j]);
    }
    /* assign: intercept 0, then term numbers in R's order f1, x, f1:x, f1:f2 */
    const size_t assign[9] = {0, 1, 1, 2, 3, 3, 4, 4, 4};
    for (size_t j = 0; j < 9; j++) assert_int_equal(stats_design_col_term(d, j), assign[j]);
    assert_int_equal(stats_design_nterms(d), 4);
    assert_string_equal(stats_design_term_label(d, 2), "f1:x");
    assert_string_equal(stats_design_term_label(d, 3), "f1:f2");
    assert_null(stats_design_term_label(d, 4));
    assert_null(stats_design_colname(d, 9));
    assert_true(stats_design_has_intercept(d));
    assert_string_equal(stats_design_response(d), "y");
    assert_true(stats_design_y(d)[2] == 5.3);
    assert_int_equal(stats_design_n(d), 12);
    stats_design_free(d);
}

static void test_levels(void **state)
{
    (void)state;
    stats_design_column cols[6];
    stats_design_frame fr = small_frame(cols);
    /* caller's order: c is the reference; an unused level is dropped */
    const char *const order[4] = {"c", "zz", "a", "b"};
    cols[0].levels = order;
    cols[0].nlevels = 4;
    stats_design *d = build_ok("y ~ f1 + (1 | g)", &fr);
    char buf[128];
    names_str(d, buf, sizeof buf);
    assert_string_equal(buf, "(Intercept),f1a,f1b");
    assert_string_equal(stats_design_factor_level(d, "f1", 0), "c");
    assert_string_equal(stats_design_factor_level(d, "f1", 2), "b");
    assert_null(stats_design_factor_level(d, "f1", 3));
    assert_null(stats_design_factor_level(d, "x", 0));
    stats_design_free(d);
    const char *const partial[2] = {"a", "b"};
    cols[0].levels = partial;
    cols[0].nlevels = 2;
    char msg[256];
    assert_int_equal(build_err("y ~ f1 + (1 | g)", &fr, msg, sizeof msg), STATS_DESIGN_E_LEVEL);
    assert_non_null(strstr(msg, "'c'"));
    cols[0].levels = NULL;
    cols[0].nlevels = 0;

    /* random terms: factor lhs coded as R does, group interaction levels first-slowest */
    d = build_ok("y ~ x + (0 + f2 | g) + (1 | f1:f2) + (1 | g)", &fr);
    assert_int_equal(stats_design_nre(d), 3);
    /* levels 4, 6, 4 increase once, so lme4 reorders by rev(order(nlevels)) */
    assert_string_equal(stats_design_re_group(d, 0), "f1:f2");
    assert_string_equal(stats_design_re_group(d, 1), "g");
    assert_string_equal(stats_design_re_group(d, 2), "g");
    assert_string_equal(stats_design_re_name(d, 1), "g");
    assert_string_equal(stats_design_re_name(d, 2), "g.1");
    assert_int_equal(stats_design_re_k(d, 2), 2);
    assert_string_equal(stats_design_re_colname(d, 2, 0), "f2u");
    assert_string_equal(stats_design_re_colname(d, 2, 1), "f2v");
    assert_int_equal(stats_design_re_k(d, 1), 1);
    assert_int_equal(stats_design_re_nlevels(d, 0), 6);
    assert_string_equal(stats_design_re_level(d, 0, 0), "a:u");
    assert_string_equal(stats_design_re_level(d, 0, 1), "a:v");
    assert_string_equal(stats_design_re_level(d, 0, 5), "c:v");
    assert_null(stats_design_re_level(d, 0, 6));
    assert_int_equal(stats_design_re_index(d, 0)[0], 2);   /* b:u */
    assert_int_equal(stats_design_re_index(d, 0)[1], 1);   /* a:v */
    assert_true(stats_design_re_Z(d, 2)[0] == 1.0 && stats_design_re_Z(d, 2)[1] == 0.0);
    assert_true(stats_design_re_Z(d, 2)[2] == 0.0 && stats_design_re_Z(d, 2)[3] == 1.0);
    assert_null(stats_design_re_group(d, 3));
    assert_null(stats_design_re_Z(d, 3));
    assert_int_equal(stats_design_re_k(d, 3), 0);
    stats_design_free(d);

    /* a numeric column as a grouping factor sorts numerically */
    d = build_ok("y ~ x + (1 | d)", &fr);
    assert_string_equal(stats_design_re_level(d, 0, 0), "2");
    assert_string_equal(stats_design_re_level(d, 0, 1), "2.5");
    assert_string_equal(stats_design_re_level(d, 0, 2), "10");
    stats_design_free(d);
}

static void test_errors(void **state)
{
    (void)state;
    stats_design_column cols[8];
    stats_design_frame fr = small_frame(cols);
    static const double yc[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    static const double xn[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, INFINITY};
    cols[6] = (stats_design_column){"yc", STATS_DESIGN_NUMERIC, yc, NULL, NULL, 0};
    cols[7] = (stats_design_column){"xn", STATS_DESIGN_NUMERIC, xn, NULL, NULL, 0};
    fr.ncol = 8;
    struct { const char *f; int rc; const char *msg; } cases[] = {
        {"nosuch ~ x", STATS_DESIGN_E_NO_COLUMN, "nosuch"},
        {"y ~ nosuch", STATS_DESIGN_E_NO_COLUMN, "nosuch"},
        {"y ~ I(nosuch * 2)", STATS_DESIGN_E_NO_COLUMN, "nosuch"},
        {"y ~ x + (1 | nosuch)", STATS_DESIGN_E_NO_COLUMN, "nosuch"},
        {"f1 ~ x", STATS_DESIGN_E_OUTCOME_TEXT, "f1"},
        {"yc ~ x", STATS_DESIGN_E_CONSTANT_OUTCOME, "yc"},
        {"y ~ I(f1 * 2)", STATS_DESIGN_E_TEXT_IN_EXPR, "f1"},
        {"y ~ xn", STATS_DESIGN_E_NONFINITE, "row 12"},
        {"xn ~ x", STATS_DESIGN_E_NONFINITE, "row 12"},
        {"y ~ factor(xn)", STATS_DESIGN_E_NONFINITE, "row 12"},
        {"y ~ I(x / (x - 0.5))", STATS_DESIGN_E_NONFINITE, "row 1"},
        {"y ~ x + I(2 * x)", STATS_DESIGN_E_RANK, "'I(2 * x)' is a linear combination of 'x'"},
        {"y ~ f1 + I(x - x)", STATS_DESIGN_E_RANK, "'I(x - x)' is all zero"},
        {"y ~ 0 + f1 + f2 + I(x * 0 + 1)", STATS_DESIGN_E_RANK, "'f1a', 'f1b', 'f1c'"},
        {"y ~ x + (1 | f1:f2:x)", STATS_DESIGN_E_TOO_MANY_LEVELS, "12 coefficients for 12 rows"},
    };
    char msg[256];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int rc = build_err(cases[i].f, &fr, msg, sizeof msg);
        if (rc != cases[i].rc || !strstr(msg, cases[i].msg))
            fprintf(stderr, "'%s': %d %s\n", cases[i].f, rc, msg);
        assert_int_equal(rc, cases[i].rc);
        assert_non_null(strstr(msg, cases[i].msg));
    }
    /* single-level factors: fixed and grouping */
    static const char *one[12] = {"k", "k", "k", "k", "k", "k", "k", "k", "k", "k", "k", "k"};
    cols[5].text = one;
    assert_int_equal(build_err("y ~ x + (1 | g)", &fr, msg, sizeof msg), STATS_DESIGN_E_ONE_LEVEL);
    assert_non_null(strstr(msg, "grouping factor 'g'"));
    assert_int_equal(build_err("y ~ x + g", &fr, msg, sizeof msg), STATS_DESIGN_E_ONE_LEVEL);
    assert_non_null(strstr(msg, "factor 'g'"));
    cols[5].text = G;
    /* empty frame, column without data, NULL arguments */
    stats_design_frame empty = {0, 8, cols};
    assert_int_equal(build_err("y ~ x", &empty, msg, sizeof msg), STATS_DESIGN_E_EMPTY);
    cols[2].num = NULL;
    assert_int_equal(build_err("y ~ x", &fr, msg, sizeof msg), STATS_DESIGN_E_ARG);
    cols[2].num = X1;
    cols[0].text = NULL;
    assert_int_equal(build_err("y ~ x + (1 | f1)", &fr, msg, sizeof msg), STATS_DESIGN_E_ARG);
    cols[0].text = F1;
    stats_formula *f;
    assert_int_equal(stats_formula_parse("y ~ x", &f, NULL), 0);
    stats_design *d;
    assert_int_equal(stats_design_build(NULL, &fr, &d, NULL), STATS_DESIGN_E_ARG);
    assert_int_equal(stats_design_build(f, NULL, &d, NULL), STATS_DESIGN_E_ARG);
    assert_int_equal(stats_design_build(f, &fr, NULL, NULL), STATS_DESIGN_E_ARG);
    stats_formula_free(f);
    stats_design_free(NULL);
}

/* emmeans' default grid rows times lme4's beta give emmeans' emmean and SE. */
static void check_grid_dataset(const char *stem)
{
    char path[512], rel[128];
    snprintf(rel, sizeof rel, "data/stats/%s.ref.json", stem);
    TU_REQUIRE_SHARED(path, rel);
    cJSON *ref = json_read(path);
    snprintf(rel, sizeof rel, "data/stats/%s.csv", stem);
    TU_REQUIRE_SHARED(path, rel);
    table t;
    table_read(&t, path, jget(ref, "columns"));
    stats_design_frame fr = {t.n, t.ncol, t.cols};
    const cJSON *models = jget(ref, "models");
    size_t checked = 0;
    for (int i = 0; i < cJSON_GetArraySize(models); i++) {
        const cJSON *m = cJSON_GetArrayItem(models, i);
        const cJSON *pw = cJSON_GetObjectItemCaseSensitive(m, "pairwise");
        if (!cJSON_IsArray(pw) || cJSON_GetArraySize(pw) == 0) continue;
        stats_design *d = build_ok(cJSON_GetStringValue(jget(m, "formula")), &fr);
        size_t p = stats_design_p(d);
        const cJSON *fe = jget(m, "fixef");
        const cJSON *V = jget(jget(m, "vcov_fixef"), "unadjusted");
        for (int k = 0; k < cJSON_GetArraySize(pw); k++) {
            const cJSON *blk = cJSON_GetArrayItem(pw, k);
            const char *spec = cJSON_GetStringValue(jget(blk, "spec"));
            assert_true(spec[0] == '~');
            const cJSON *em = jget(jget(blk, "satterthwaite"), "emmeans");
            size_t nl;
            assert_int_equal(stats_design_ref_grid_size(d, spec + 1, &nl), 0);
            assert_int_equal(nl, (size_t)cJSON_GetArraySize(em));
            double *L = calloc(nl * p, sizeof *L);
            stats_design_error de;
            assert_int_equal(stats_design_ref_grid(d, spec + 1, L, &de), 0);
            for (size_t l = 0; l < nl; l++) {
                const cJSON *e = cJSON_GetArrayItem(em, (int)l);
                assert_string_equal(stats_design_factor_level(d, spec + 1, l),
                                    cJSON_GetStringValue(jget(e, "level")));
                double est = 0, var = 0;
                for (size_t a = 0; a < p; a++) {
                    est += L[l * p + a] * jnum(cJSON_GetArrayItem(fe, (int)a), "estimate");
                    for (size_t b = 0; b < p; b++)
                        var += L[l * p + a] * L[l * p + b] *
                               cJSON_GetArrayItem(cJSON_GetArrayItem(V, (int)a), (int)b)->valuedouble;
                }
                double want = jnum(e, "emmean"), wse = jnum(e, "SE");
                if (fabs(est - want) > 1e-9 * fabs(want) || fabs(sqrt(var) - wse) > 1e-8 * wse)
                    fprintf(stderr, "%s %s %zu: %.15g vs %.15g, SE %.15g vs %.15g\n", stem, spec,
                            l, est, want, sqrt(var), wse);
                assert_true(fabs(est - want) <= 1e-9 * fabs(want));
                assert_true(fabs(sqrt(var) - wse) <= 1e-8 * wse);
                checked++;
            }
            free(L);
        }
        stats_design_free(d);
    }
    assert_true(checked > 0);
    table_free(&t);
    cJSON_Delete(ref);
}

static void test_grid_references(void **state)
{
    (void)state;
    check_grid_dataset("cake");
    check_grid_dataset("orthodont");
    check_grid_dataset("ergostool");
    check_grid_dataset("sim_cohort_6335");
}

/* Averaging over another factor with equal weights; an interaction with a numeric at its
 * mean; I() evaluated at the column means. */
static void test_grid_rules(void **state)
{
    (void)state;
    stats_design_column cols[6];
    stats_design_frame fr = small_frame(cols);
    stats_design *d = build_ok("y ~ f1 * f2 + I(x^2)", &fr);
    size_t nl, p = stats_design_p(d);
    assert_int_equal(stats_design_ref_grid_size(d, "f2", &nl), 0);
    assert_int_equal(nl, 2);
    double L[2 * 7];
    assert_int_equal(stats_design_ref_grid(d, "f2", L, NULL), 0);
    /* columns (Intercept), f1b, f1c, f2v, I(x^2), f1b:f2v, f1c:f2v */
    double xbar = 0;
    for (int i = 0; i < 12; i++) xbar += X1[i];
    xbar /= 12;
    const double want[2][7] = {{1, 1.0 / 3, 1.0 / 3, 0, xbar * xbar, 0, 0},
                               {1, 1.0 / 3, 1.0 / 3, 1, xbar * xbar, 1.0 / 3, 1.0 / 3}};
    char buf[128];
    names_str(d, buf, sizeof buf);
    assert_string_equal(buf, "(Intercept),f1b,f1c,f2v,I(x^2),f1b:f2v,f1c:f2v");
    for (size_t l = 0; l < 2; l++)
        for (size_t j = 0; j < p; j++) assert_true(fabs(L[l * p + j] - want[l][j]) < 1e-14);
    stats_design_error de;
    assert_int_equal(stats_design_ref_grid(d, "x", L, &de), STATS_DESIGN_E_NOT_FACTOR);
    assert_non_null(strstr(de.msg, "'x'"));
    assert_int_equal(stats_design_ref_grid_size(d, "nosuch", &nl), STATS_DESIGN_E_NOT_FACTOR);
    assert_int_equal(stats_design_ref_grid(d, NULL, L, &de), STATS_DESIGN_E_NOT_FACTOR);
    assert_int_equal(stats_design_ref_grid(d, "f1", NULL, &de), STATS_DESIGN_E_ARG);
    assert_int_equal(stats_design_ref_grid_size(d, "f1", NULL), STATS_DESIGN_E_ARG);
    stats_design_free(d);
}

/* Four 32-level factors: 32^4 > STATS_DESIGN_MAX_GRID_CELLS grid cells. */
static void test_grid_too_large(void **state)
{
    (void)state;
    enum { N = 400 };
    static char lab[32][16];
    const char **f[4];
    double *y = malloc(N * sizeof *y);
    stats_design_column cols[5];
    uint64_t s = 88172645463325252ULL;
    for (int l = 0; l < 32; l++) snprintf(lab[l], sizeof lab[l], "L%02d", l);
    for (int k = 0; k < 4; k++) {
        f[k] = malloc(N * sizeof *f[k]);
        for (int i = 0; i < N; i++) {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            f[k][i] = lab[i < 32 ? i : (int)(s % 32)];
        }
    }
    for (int i = 0; i < N; i++) y[i] = (double)(i % 17) * 0.37;
    static const char *names[4] = {"a", "b", "c", "e"};
    for (int k = 0; k < 4; k++) cols[k] = (stats_design_column){names[k], STATS_DESIGN_TEXT, NULL, f[k], NULL, 0};
    cols[4] = (stats_design_column){"y", STATS_DESIGN_NUMERIC, y, NULL, NULL, 0};
    stats_design_frame fr = {N, 5, cols};
    stats_design *d = build_ok("y ~ a + b + c + e", &fr);
    double *L = malloc(32 * stats_design_p(d) * sizeof *L);
    stats_design_error de;
    assert_int_equal(stats_design_ref_grid(d, "a", L, &de), STATS_DESIGN_E_TOO_LARGE);
    assert_non_null(strstr(de.msg, "1000000"));
    free(L);
    stats_design_free(d);
    for (int k = 0; k < 4; k++) free(f[k]);
    free(y);
}

/* within(x, g) and between(x, g): the group means of x by hand (G has 4 levels of 3 rows),
 * their sum is x, and a text x is refused. */
static void test_decomposed(void **state)
{
    (void)state;
    stats_design_column cols[6];
    stats_design_frame fr = small_frame(cols);
    stats_design *d = build_ok("y ~ within(x, g) + between(x, g) + (1 | g)", &fr);
    char buf[256];
    names_str(d, buf, sizeof buf);
    assert_string_equal(buf, "(Intercept),within(x, g),between(x, g)");
    const double *X = stats_design_X(d);
    for (size_t i = 0; i < 12; i++) {
        size_t g0 = i / 3 * 3;
        double m = (X1[g0] + X1[g0 + 1] + X1[g0 + 2]) / 3;
        assert_true(fabs(X[i * 3 + 2] - m) < 1e-14);
        assert_true(fabs(X[i * 3 + 1] - (X1[i] - m)) < 1e-14);
        assert_true(fabs(X[i * 3 + 1] + X[i * 3 + 2] - X1[i]) < 1e-14);
    }
    stats_design_free(d);
    char msg[256];
    assert_int_equal(build_err("y ~ within(f1, g)", &fr, msg, sizeof msg), STATS_DESIGN_E_TEXT_IN_EXPR);
    assert_non_null(strstr(msg, "within(f1, g)"));
    assert_int_equal(build_err("y ~ between(x, nosuch)", &fr, msg, sizeof msg), STATS_DESIGN_E_NO_COLUMN);
    assert_non_null(strstr(msg, "nosuch"));
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < STATS_DESIGN_STATUS_COUNT; s++) assert_null(strstr(stats_design_strerror(s), "unknown"));
    assert_non_null(strstr(stats_design_strerror(STATS_DESIGN_STATUS_COUNT), "unknown"));
    assert_non_null(strstr(stats_design_strerror(-1), "unknown"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coding),          cmocka_unit_test(test_levels),
        cmocka_unit_test(test_decomposed),
        cmocka_unit_test(test_errors),          cmocka_unit_test(test_grid_references),
        cmocka_unit_test(test_grid_rules),      cmocka_unit_test(test_grid_too_large),
        cmocka_unit_test(test_strerror),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
