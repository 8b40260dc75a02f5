/* test_fitstats.c - what `fit` reports besides the fit itself (stats/lmmstat.h, stats/contrast.h
 * through src/fit/fit.c): random slopes, correlated and uncorrelated, on a cohort simulated with a
 * known random slope; the within/between decomposition and the test that the two slopes are
 * equal; R^2 and ICC; Wald intervals; the likelihood-ratio test of two stored fits; pairwise
 * adjustments.  Every expected value is R's (lme4 1.1-31, lmerTest 3.1-3, emmeans 1.8.4-1),
 * written by tests/data/stats/make_refs.R into tests/data/stats/refs.json, except the
 * designed values of the simulation, which the estimates must reach within a few SE. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "fit/fit.h"
#include "ingest/ingest.h"
#include "stats/lmm.h"
#include "testutil.h"

#include <gsl/gsl_errno.h>

#define REFS "tests/data/stats/refs.json"
#define SLOPE_CSV "tests/data/stats/slope_sim.csv"

static char tmpdir[256];
static cJSON *refs;

static int setup(void **state)
{
    (void)state;
    refs = tu_read_json(REFS);
    if (!refs)
        return -1;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_fitstats");
}

static int teardown(void **state)
{
    (void)state;
    cJSON_Delete(refs);
    return tu_rmtree(tmpdir);
}

static sqlite3 *open_db(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    remove(path);
    sqlite3 *db = NULL;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    return db;
}

static void import_path(sqlite3 *db, const char *slope_table, const char *path)
{
    size_t n = 0;
    pl_err err;
    pl_clear(&err);
    if (ingest_table_csv(db, slope_table, path, &n, &err))
        fail_msg("import %s: %s", path, err.msg);
    assert_true(n > 0);
}

/* slope_sim.csv as a design frame (pitcher text, x, y, w numeric). */
typedef struct slope_table {
    size_t n, ncol;
    char **pitcher, *buf;
    double *x, *y, *w;
    stats_design_column cols[4];
} slope_table;

static void table_read_csv(slope_table *t)
{
    memset(t, 0, sizeof *t);
    size_t len = 0;
    t->buf = tu_read_file(SLOPE_CSV, &len);
    assert_non_null(t->buf);
    size_t cap = 0;
    for (size_t i = 0; i < len; i++)
        cap += t->buf[i] == '\n';
    t->pitcher = calloc(cap, sizeof *t->pitcher);
    t->x = calloc(cap, sizeof *t->x);
    t->y = calloc(cap, sizeof *t->y);
    t->w = calloc(cap, sizeof *t->w);
    char *save = NULL, *line = strtok_r(t->buf, "\n", &save); /* header */
    while ((line = strtok_r(NULL, "\n", &save)) != NULL) {
        char *c1 = strchr(line, ','), *c2 = c1 ? strchr(c1 + 1, ',') : NULL, *c3 = c2 ? strchr(c2 + 1, ',') : NULL;
        assert_non_null(c3);
        *c1 = 0;
        t->pitcher[t->n] = line;
        t->x[t->n] = strtod(c1 + 1, NULL);
        t->y[t->n] = strtod(c2 + 1, NULL);
        t->w[t->n] = strtod(c3 + 1, NULL);
        t->n++;
    }
    t->ncol = 4;
    t->cols[0] = (stats_design_column){"pitcher", STATS_DESIGN_TEXT, NULL, (const char *const *)t->pitcher, NULL, 0};
    t->cols[1] = (stats_design_column){"x", STATS_DESIGN_NUMERIC, t->x, NULL, NULL, 0};
    t->cols[2] = (stats_design_column){"y", STATS_DESIGN_NUMERIC, t->y, NULL, NULL, 0};
    t->cols[3] = (stats_design_column){"w", STATS_DESIGN_NUMERIC, t->w, NULL, NULL, 0};
}

static void table_free_csv(slope_table *t)
{
    free(t->pitcher);
    free(t->x);
    free(t->y);
    free(t->w);
    free(t->buf);
}

static const cJSON *jget(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!v)
        fail_msg("JSON lacks key %s", k);
    return v;
}

static double jnum(const cJSON *o, const char *k)
{
    const cJSON *v = jget(o, k);
    if (cJSON_IsNull(v))
        return NAN;
    if (!cJSON_IsNumber(v))
        fail_msg("JSON key %s is not a number", k);
    return v->valuedouble;
}

static const char *jstr(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

static void check_num(const char *id, const char *what, double got, double want, double rel)
{
    double d = fabs(got - want);
    if (!(d <= rel * fabs(want)) && !(d <= 1e-12))
        fail_msg("%s %s: got %.17g want %.17g (rel %.3g, tolerance %.1g)", id, what, got, want,
                 want != 0 ? d / fabs(want) : d, rel);
}

/* |got - want| within tol of scale (an interval limit near 0 measured against its SE). */
static void check_scaled(const char *id, const char *what, double got, double want, double tol, double scale)
{
    if (!(fabs(got - want) <= tol * scale))
        fail_msg("%s %s: got %.17g want %.17g (diff %.3g of scale %.3g, tolerance %.1g)", id, what, got, want,
                 fabs(got - want), scale, tol);
}

static const cJSON *ref_model(const char *id)
{
    const cJSON *m;
    cJSON_ArrayForEach(m, jget(refs, "models"))
        if (strcmp(jstr(m, "id"), id) == 0)
            return m;
    fail_msg("no reference model %s", id);
    return NULL;
}

/* The JSON of a fit_result, parsed. */
static cJSON *result_json(const fit_result *r)
{
    sbuf b;
    sbuf_init(&b);
    fit_result_json(r, &b);
    assert_false(sbuf_failed(&b));
    cJSON *j = cJSON_Parse(sbuf_str(&b));
    sbuf_free(&b);
    assert_non_null(j);
    return j;
}

/* R's names for the decomposition columns (make_refs.R computes them as wx and bx). */
static const char *r_name(const char *ours)
{
    if (!ours)
        return NULL;
    if (strcmp(ours, "within(x, pitcher)") == 0)
        return "wx";
    if (strcmp(ours, "between(x, pitcher)") == 0)
        return "bx";
    return ours;
}

static int same(const char *a, const char *b) { return (!a && !b) || (a && b && strcmp(a, b) == 0); }

/* Fixed effects (estimate, SE, df, t, p), VarCorr rows, sigma, criterion, R^2, ICC and Wald
 * intervals of the result against the reference record. */
static void check_model(const char *id, const cJSON *got, int slope)
{
    const cJSON *ref = ref_model(id);
    double fe = slope ? 2e-5 : 1e-6, se = slope ? 1e-4 : 1e-6, vc = slope ? 1e-3 : 1e-4;
    const cJSON *rf, *gf;
    size_t k = 0;
    cJSON_ArrayForEach(rf, jget(ref, "fixef")) {
        const cJSON *g = cJSON_GetArrayItem(jget(got, "fixef"), (int)k++);
        assert_non_null(g);
        assert_string_equal(r_name(jstr(g, "term")), jstr(rf, "term"));
        check_num(id, "estimate", jnum(g, "estimate"), jnum(rf, "estimate"), fe);
        check_num(id, "std_error", jnum(g, "std_error"), jnum(rf, "std_error"), se);
        check_num(id, "df", jnum(g, "df_satterthwaite"), jnum(rf, "df"), slope ? 1e-3 : 1e-5);
        check_num(id, "t", jnum(g, "t_value"), jnum(rf, "t"), se);
        check_num(id, "p", jnum(g, "p_satterthwaite"), jnum(rf, "p"), slope ? 1e-2 : 1e-4);
    }
    assert_int_equal(k, cJSON_GetArraySize(jget(got, "fixef")));
    const cJSON *vct = jget(jget(got, "varcorr"), "table");
    k = 0;
    cJSON_ArrayForEach(rf, jget(ref, "varcorr")) {
        gf = cJSON_GetArrayItem(vct, (int)k++);
        assert_non_null(gf);
        assert_true(same(jstr(gf, "grp"), jstr(rf, "grp")));
        assert_true(same(r_name(jstr(gf, "var1")), jstr(rf, "var1")));
        assert_true(same(r_name(jstr(gf, "var2")), jstr(rf, "var2")));
        check_num(id, "sdcor", jnum(gf, "sdcor"), jnum(rf, "sdcor"), vc);
    }
    assert_int_equal(k, cJSON_GetArraySize(vct));
    check_num(id, "sigma", jnum(got, "sigma"), jnum(ref, "sigma"), vc);
    const char *crit = cJSON_IsTrue(jget(ref, "REML")) ? "REMLcrit" : "deviance";
    check_num(id, crit, jnum(got, cJSON_IsTrue(jget(ref, "REML")) ? "REMLcrit" : "deviance_ML"), jnum(ref, crit), 1e-9);
    const cJSON *r2 = jget(ref, "r2");
    check_num(id, "R2 marginal", jnum(jget(got, "r2"), "marginal"), jnum(r2, "marginal"), vc);
    check_num(id, "R2 conditional", jnum(jget(got, "r2"), "conditional"), jnum(r2, "conditional"), vc);
    const cJSON *icc = cJSON_GetArrayItem(jget(r2, "icc"), 0), *gicc = cJSON_GetArrayItem(jget(got, "icc"), 0);
    assert_non_null(gicc);
    assert_int_equal(cJSON_GetArraySize(jget(got, "icc")), 1);
    assert_string_equal(jstr(gicc, "group"), jstr(icc, "group"));
    check_num(id, "ICC", jnum(gicc, "icc"), jnum(icc, "icc"), vc);
    /* and performance's independent implementation, where the record has it */
    const cJSON *pf = cJSON_GetObjectItemCaseSensitive(ref, "r2_performance");
    if (cJSON_IsObject(pf)) {
        check_num(id, "R2 marginal (performance)", jnum(jget(got, "r2"), "marginal"), jnum(pf, "marginal"), vc);
        check_num(id, "R2 conditional (performance)", jnum(jget(got, "r2"), "conditional"), jnum(pf, "conditional"), vc);
        check_num(id, "ICC (performance)", jnum(gicc, "icc"), jnum(pf, "icc"), vc);
    }
    k = 0;
    cJSON_ArrayForEach(rf, jget(ref, "confint_wald")) {
        gf = cJSON_GetArrayItem(jget(got, "confint"), (int)k++);
        assert_non_null(gf);
        assert_string_equal(r_name(jstr(gf, "term")), jstr(rf, "term"));
        assert_string_equal(jstr(gf, "method"), "wald");
        double width = jnum(rf, "upper") - jnum(rf, "lower");
        check_scaled(id, "Wald lower", jnum(gf, "lower"), jnum(rf, "lower"), se, width);
        check_scaled(id, "Wald upper", jnum(gf, "upper"), jnum(rf, "upper"), se, width);
        check_num(id, "level", jnum(gf, "level"), 0.95, 1e-15);
    }
}

static cJSON *fit_json_w(sqlite3 *db, const char *text, int reml, const char *label, const char *decompose,
                         const char *weights)
{
    fit_options o;
    fit_options_default(&o);
    o.weights = weights;
    o.reml = reml;
    o.label = label;
    o.confint = FIT_CI_WALD;
    if (decompose) {
        o.decompose = decompose;
        o.decompose_group = "pitcher";
    }
    fit_result *r = NULL;
    pl_err err;
    pl_clear(&err);
    if (fit_run(db, "slope", text, &o, &r, &err))
        fail_msg("%s: %s", text, err.msg);
    assert_true(r->converged);
    cJSON *j = result_json(r);
    fit_result_free(r);
    return j;
}

static cJSON *fit_json(sqlite3 *db, const char *text, int reml, const char *label, const char *decompose)
{
    return fit_json_w(db, text, reml, label, decompose, NULL);
}

/* (1 + x | g), ML and REML, and (1 | g) + (0 + x | g), against lme4; the designed slope SD
 * (0.8) and correlation (0.3) reached within about two of their standard errors (about 0.1
 * and 0.15 with 40 pitchers). */
static void test_random_slopes(void **state)
{
    (void)state;
    sqlite3 *db = open_db("slopes.db");
    import_path(db, "slope", SLOPE_CSV);
    cJSON *j = fit_json(db, "y ~ x + (1 + x | pitcher)", 1, "slope_REML", NULL);
    check_model("slope_REML", j, 1);
    const cJSON *vct = jget(jget(j, "varcorr"), "table");
    double sd_slope = jnum(cJSON_GetArrayItem(vct, 2), "sdcor"), cor = jnum(cJSON_GetArrayItem(vct, 1), "sdcor");
    const cJSON *truth = jget(refs, "true_parameters");
    assert_true(fabs(sd_slope - jnum(truth, "sd_slope")) < 0.2);
    assert_true(fabs(cor - jnum(truth, "cor")) < 0.3);
    cJSON_Delete(j);
    j = fit_json(db, "y ~ x + (1 + x | pitcher)", 0, "slope_ML", NULL);
    check_model("slope_ML", j, 1);
    cJSON_Delete(j);
    j = fit_json(db, "y ~ x + (1 | pitcher) + (0 + x | pitcher)", 0, "uncorr_ML", NULL);
    check_model("uncorr_ML", j, 1);
    cJSON_Delete(j);
    j = fit_json(db, "y ~ x + (1 | pitcher)", 0, "int_ML", NULL);
    check_model("int_ML", j, 0);
    cJSON_Delete(j);
    /* prior weights: lmer(weights = w), REML and ML with a random slope */
    j = fit_json_w(db, "y ~ x + (1 | pitcher)", 1, "weighted_REML", NULL, "w");
    check_model("weighted_REML", j, 0);
    cJSON_Delete(j);
    j = fit_json_w(db, "y ~ x + (1 + x | pitcher)", 0, "weighted_slope_ML", NULL, "w");
    check_model("weighted_slope_ML", j, 1);
    cJSON_Delete(j);
    db_close(db);
}

/* --decompose x --group pitcher: the within and between slopes as lme4 fits wx and bx, and
 * lmerTest's contest1D of (0, 1, -1) for their equality; with a random within slope too. */
static void test_decompose(void **state)
{
    (void)state;
    sqlite3 *db = open_db("decompose.db");
    import_path(db, "slope", SLOPE_CSV);
    const char *ids[2] = {"decompose_REML", "decompose_slope_REML"};
    const char *formulas[2] = {"y ~ (1 | pitcher)", "y ~ (1 + within(x, pitcher) | pitcher)"};
    for (int k = 0; k < 2; k++) {
        cJSON *j = fit_json(db, formulas[k], 1, NULL, "x");
        check_model(ids[k], j, k == 1);
        const cJSON *want = jget(jget(refs, "equal_slopes"), ids[k]), *got = jget(j, "equal_slopes");
        double tol = k ? 1e-3 : 1e-5;
        check_num(ids[k], "equal estimate", jnum(got, "estimate"), jnum(want, "estimate"), tol);
        check_num(ids[k], "equal se", jnum(got, "se"), jnum(want, "se"), tol);
        check_num(ids[k], "equal df", jnum(got, "df"), jnum(want, "df"), tol);
        check_num(ids[k], "equal t", jnum(got, "t"), jnum(want, "t"), tol);
        check_num(ids[k], "equal p", jnum(got, "p"), jnum(want, "p"), tol);
        /* the designed within slope (1.5) within 2.5 SE */
        const cJSON *w = cJSON_GetArrayItem(jget(j, "fixef"), 1);
        assert_string_equal(jstr(w, "term"), "within(x, pitcher)");
        assert_true(fabs(jnum(w, "estimate") - 1.5) < 2.5 * jnum(w, "std_error"));
        /* slopes[]: the two rows with t intervals on their Satterthwaite df */
        const cJSON *s0 = cJSON_GetArrayItem(jget(got, "slopes"), 0);
        assert_string_equal(jstr(s0, "term"), "within(x, pitcher)");
        assert_true(jnum(s0, "lower") < jnum(s0, "estimate") && jnum(s0, "estimate") < jnum(s0, "upper"));
        double half = jnum(s0, "upper") - jnum(s0, "estimate");
        assert_true(half > 1.959964 * jnum(s0, "se")); /* t quantile above the normal one */
        cJSON_Delete(j);
    }
    /* refused: a group without --decompose's partner, a name that is not a column name */
    fit_options o;
    fit_options_default(&o);
    o.decompose = "x y";
    o.decompose_group = "pitcher";
    fit_result *r = NULL;
    pl_err err;
    assert_int_equal(fit_run(db, "slope", "y ~ (1 | pitcher)", &o, &r, &err), PL_EUSAGE);
    assert_null(r);
    assert_non_null(strstr(err.msg, "plain column names"));
    db_close(db);
}

static const cJSON *find_id(const cJSON *arr, const char *id)
{
    const cJSON *m;
    cJSON_ArrayForEach(m, arr)
        if (strcmp(jstr(m, "id"), id) == 0)
            return m;
    fail_msg("no reference %s", id);
    return NULL;
}

/* fit_run on the "slope" table with a label, parsed JSON. */
static cJSON *run_json_label(sqlite3 *db, const char *text, const char *weights, const char *label)
{
    fit_options o;
    fit_options_default(&o);
    o.weights = weights;
    o.label = label;
    fit_result *r = NULL;
    pl_err err;
    if (fit_run(db, "slope", text, &o, &r, &err))
        fail_msg("%s: %s", text, err.msg);
    cJSON *j = result_json(r);
    fit_result_free(r);
    return j;
}

/* anova(m1, m2) of stored fits: the chi-square, df, p and the AIC/BIC/logLik slope_table; REML fits
 * are refitted by ML first, and either order of the names gives the same test. */
static void test_lrt(void **state)
{
    (void)state;
    sqlite3 *db = open_db("lrt.db");
    import_path(db, "slope", SLOPE_CSV);
    cJSON_Delete(fit_json(db, "y ~ x + (1 | pitcher)", 1, "int", NULL));
    cJSON_Delete(fit_json(db, "y ~ x + (1 + x | pitcher)", 1, "slope", NULL));
    cJSON_Delete(fit_json(db, "y ~ x + (1 | pitcher) + (0 + x | pitcher)", 0, "uncorr", NULL));
    const cJSON *want = jget(refs, "anova_int_slope");
    for (int order = 0; order < 2; order++) {
        fit_lrt *t = NULL;
        pl_err err;
        if (fit_lrt_run(db, order ? "slope" : "int", order ? "int" : "slope", &t, &err))
            fail_msg("lrt: %s", err.msg);
        check_num("lrt", "chisq", t->chisq, jnum(want, "chisq"), 1e-6);
        check_num("lrt", "df", t->df, jnum(want, "df"), 0);
        check_num("lrt", "p", t->p, jnum(want, "p"), 1e-5);
        for (int k = 0; k < 2; k++) {
            const cJSON *m = cJSON_GetArrayItem(jget(want, "models"), k);
            assert_int_equal(t->models[k].npar, (size_t)jnum(m, "npar"));
            check_num("lrt", "aic", t->models[k].aic, jnum(m, "aic"), 1e-9);
            check_num("lrt", "bic", t->models[k].bic, jnum(m, "bic"), 1e-9);
            check_num("lrt", "logLik", t->models[k].loglik, jnum(m, "loglik"), 1e-9);
        }
        assert_string_equal(t->models[0].name, "int");
        sbuf b;
        sbuf_init(&b);
        fit_lrt_json(t, &b);
        cJSON *j = cJSON_Parse(sbuf_str(&b));
        assert_non_null(j);
        check_num("lrt json", "chisq", jnum(j, "chisq"), t->chisq, 1e-15);
        assert_string_equal(jstr(cJSON_GetArrayItem(jget(j, "models"), 1), "name"), "slope");
        cJSON_Delete(j);
        sbuf_free(&b);
        fit_lrt_free(t);
    }
    fit_lrt *t = NULL;
    pl_err err;
    assert_int_equal(fit_lrt_run(db, "uncorr", "slope", &t, &err), PL_OK);
    check_num("lrt", "chisq uncorr", t->chisq, jnum(jget(refs, "anova_uncorr_slope"), "chisq"), 1e-4);
    check_num("lrt", "p uncorr", t->p, jnum(jget(refs, "anova_uncorr_slope"), "p"), 1e-4);
    fit_lrt_free(t);
    /* a linear model against the mixed one (anova(lmer, lm)): twice the logLik difference of
     * R's ML fits on 1 df; the weighted lm is refitted with its weights */
    cJSON_Delete(run_json_label(db, "y ~ x", NULL, "lm"));
    cJSON_Delete(run_json_label(db, "y ~ x", "w", "lmw"));
    assert_int_equal(fit_lrt_run(db, "lm", "int", &t, &err), PL_OK);
    double ll_lm = jnum(find_id(jget(refs, "lm"), "lm_x"), "logLik"), ll_int = jnum(ref_model("int_ML"), "logLik");
    check_num("lrt lm", "chisq", t->chisq, 2 * (ll_int - ll_lm), 1e-8);
    check_num("lrt lm", "df", t->df, 1, 0);
    assert_string_equal(t->models[0].model, "lm");
    fit_lrt_free(t);
    assert_int_equal(fit_lrt_run(db, "lmw", "slope", &t, &err), PL_OK);
    check_num("lrt lmw", "logLik", t->models[0].loglik, jnum(find_id(jget(refs, "lm"), "lm_x_weighted"), "logLik"), 1e-10);
    fit_lrt_free(t);
    assert_int_equal(fit_lrt_run(db, "int", "nosuch", &t, &err), PL_ENOTFOUND);
    assert_null(t);
    assert_non_null(strstr(err.msg, "nosuch"));
    assert_int_equal(fit_lrt_run(db, "int", "int", &t, &err), PL_EUSAGE);
    assert_null(t);
    db_close(db);
}

/* Pairwise adjustments on ergoStool against emmeans' pairs(..., adjust = a) with intervals. */
static void test_adjust(void **state)
{
    (void)state;
    char path[512];
    if (!tu_shared_path(path, sizeof path, "data/stats/ergostool.csv")) {
        fprintf(stderr, "skipping test_adjust: %s not found\n", path);
        skip();
    }
    sqlite3 *db = open_db("adjust.db");
    import_path(db, "ergo", path);
    const cJSON *a;
    cJSON_ArrayForEach(a, jget(refs, "ergo_adjust")) {
        const char *name = jstr(a, "adjust");
        fit_options o;
        fit_options_default(&o);
        assert_int_equal(stats_contrast_adjust_parse(name, &o.adjust), 0);
        fit_result *r = NULL;
        pl_err err;
        if (fit_compare(db, "ergo", "effort", "Type", "Subject", &o, &r, &err))
            fail_msg("%s", err.msg);
        cJSON *j = result_json(r);
        fit_result_free(r);
        const cJSON *blk = jget(cJSON_GetArrayItem(jget(j, "pairwise"), 0), "satterthwaite");
        char key[64];
        snprintf(key, sizeof key, "pairwise_%s", !strcmp(name, "none") ? "unadjusted" : name);
        assert_string_equal(jstr(blk, "adjust"), name);
        const cJSON *rows = jget(blk, key), *want;
        int k = 0;
        cJSON_ArrayForEach(want, jget(a, "rows")) {
            const cJSON *got = cJSON_GetArrayItem(rows, k++);
            assert_non_null(got);
            assert_string_equal(jstr(got, "contrast"), jstr(want, "contrast"));
            check_num(name, "estimate", jnum(got, "estimate"), jnum(want, "estimate"), 1e-9);
            check_num(name, "SE", jnum(got, "SE"), jnum(want, "SE"), 1e-6);
            check_num(name, "lower", jnum(got, "lower_CL"), jnum(want, "lower_CL"), 1e-6);
            check_num(name, "upper", jnum(got, "upper_CL"), jnum(want, "upper_CL"), 1e-6);
            check_num(name, "p", jnum(got, "p_value"), jnum(want, "p_value"), 1e-5);
        }
        assert_int_equal(k, 6);
        cJSON_Delete(j);
    }
    stats_contrast_adjust x;
    assert_int_equal(stats_contrast_adjust_parse("scheffe", &x), -1);
    db_close(db);
}


static cJSON *run_json(sqlite3 *db, const char *view, const char *text, const char *weights)
{
    fit_options o;
    fit_options_default(&o);
    o.weights = weights;
    fit_result *r = NULL;
    pl_err err;
    if (fit_run(db, view, text, &o, &r, &err))
        fail_msg("%s: %s", text, err.msg);
    cJSON *j = result_json(r);
    fit_result_free(r);
    return j;
}

/* No random term: lm's estimates, SEs, t, p, sigma, logLik, AIC, BIC and R^2, with and
 * without prior weights; a factor model's Type III F tests and emmeans / Tukey pairs on the
 * residual df (emmeans on the lm). */
static void check_lm(const cJSON *j, const char *id)
{
    const cJSON *ref = find_id(jget(refs, "lm"), id), *rf;
    assert_string_equal(jstr(j, "model"), "lm");
    int k = 0;
    cJSON_ArrayForEach(rf, jget(ref, "fixef")) {
        const cJSON *g = cJSON_GetArrayItem(jget(j, "fixef"), k++);
        assert_non_null(g);
        assert_string_equal(jstr(g, "term"), jstr(rf, "term"));
        double scale = jnum(rf, "std_error");
        check_scaled(id, "estimate", jnum(g, "estimate"), jnum(rf, "estimate"), 1e-8, scale);
        check_num(id, "SE", jnum(g, "std_error"), jnum(rf, "std_error"), 1e-8);
        check_num(id, "df", jnum(g, "df_satterthwaite"), jnum(ref, "df"), 0);
        check_scaled(id, "t", jnum(g, "t_value"), jnum(rf, "t"), 1e-7, 1);
        check_num(id, "p", jnum(g, "p_satterthwaite"), jnum(rf, "p"), 1e-6);
    }
    assert_int_equal(k, cJSON_GetArraySize(jget(j, "fixef")));
    check_num(id, "sigma", jnum(j, "sigma"), jnum(ref, "sigma"), 1e-10);
    check_num(id, "logLik", jnum(j, "logLik"), jnum(ref, "logLik"), 1e-10);
    check_num(id, "AIC", jnum(j, "AIC"), jnum(ref, "AIC"), 1e-10);
    check_num(id, "BIC", jnum(j, "BIC"), jnum(ref, "BIC"), 1e-10);
    check_num(id, "R2", jnum(jget(j, "r2"), "marginal"), jnum(ref, "r2"), 1e-9);
    check_num(id, "R2", jnum(jget(j, "r2"), "conditional"), jnum(ref, "r2"), 1e-9);
    assert_int_equal(cJSON_GetArraySize(jget(j, "icc")), 0);
    k = 0;
    const cJSON *rows = jget(jget(j, "anova_type3_satterthwaite"), "rows");
    cJSON_ArrayForEach(rf, jget(ref, "anova")) {
        const cJSON *g = cJSON_GetArrayItem(rows, k++);
        assert_string_equal(jstr(g, "term"), jstr(rf, "term"));
        check_num(id, "num_df", jnum(g, "num_df"), jnum(rf, "num_df"), 0);
        check_num(id, "den_df", jnum(g, "den_df"), jnum(ref, "df"), 0);
        check_num(id, "F", jnum(g, "F_value"), jnum(rf, "F_value"), 1e-8);
        check_num(id, "p(F)", jnum(g, "p_value"), jnum(rf, "p_value"), 1e-6);
    }
}

static void test_lm(void **state)
{
    (void)state;
    sqlite3 *db = open_db("lm.db");
    import_path(db, "slope", SLOPE_CSV);
    cJSON *j = run_json(db, "slope", "y ~ x", NULL);
    check_lm(j, "lm_x");
    assert_true(cJSON_IsNull(jget(j, "weights")));
    cJSON_Delete(j);
    j = run_json(db, "slope", "y ~ x", "w");
    check_lm(j, "lm_x_weighted");
    assert_string_equal(jstr(j, "weights"), "w");
    cJSON_Delete(j);
    /* Kenward-Roger df of a weighted mixed model are refused; a negative weight names its row */
    fit_options o;
    fit_options_default(&o);
    o.weights = "w";
    o.ddf = FIT_DDF_KENWARD_ROGER;
    fit_result *r = NULL;
    pl_err err;
    assert_int_equal(fit_run(db, "slope", "y ~ x + (1 | pitcher)", &o, &r, &err), PL_EUNSUPPORTED);
    assert_non_null(strstr(err.msg, "Kenward-Roger df of a weighted mixed model"));
    o.ddf = FIT_DDF_SATTERTHWAITE;
    o.weights = "x";
    assert_int_equal(fit_run(db, "slope", "y ~ 1 + (1 | pitcher)", &o, &r, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "row 1"));
    o.weights = "x";
    assert_int_equal(fit_run(db, "slope", "y ~ 1", &o, &r, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "row 1"));
    o.weights = "nosuch";
    assert_int_equal(fit_run(db, "slope", "y ~ x", &o, &r, &err), PL_ENOTFOUND);
    assert_null(r);
    char path[512];
    if (tu_shared_path(path, sizeof path, "data/stats/ergostool.csv")) {
        import_path(db, "ergo", path);
        j = run_json(db, "ergo", "effort ~ Type + factor(Subject)", NULL);
        /* R names the Subject columns Subject2..; ours are factor(Subject)2..: compare the
         * Type rows and the tests, renaming */
        const cJSON *fx;
        cJSON_ArrayForEach(fx, jget(j, "fixef")) {
            const char *t = jstr(fx, "term");
            if (!strncmp(t, "factor(Subject)", 15)) {
                char buf[32];
                snprintf(buf, sizeof buf, "Subject%s", t + 15);
                cJSON_ReplaceItemInObject((cJSON *)fx, "term", cJSON_CreateString(buf));
            }
        }
        const cJSON *an;
        cJSON_ArrayForEach(an, jget(jget(j, "anova_type3_satterthwaite"), "rows"))
            if (!strcmp(jstr(an, "term"), "factor(Subject)"))
                cJSON_ReplaceItemInObject((cJSON *)an, "term", cJSON_CreateString("Subject"));
        check_lm(j, "lm_ergo");
        const cJSON *want = jget(refs, "lm_ergo_emmeans");
        const cJSON *blk = jget(cJSON_GetArrayItem(jget(j, "pairwise"), 0), "satterthwaite"), *rf;
        int k = 0;
        cJSON_ArrayForEach(rf, jget(want, "emmeans")) {
            const cJSON *g = cJSON_GetArrayItem(jget(blk, "emmeans"), k++);
            assert_string_equal(jstr(g, "level"), jstr(rf, "level"));
            check_num("lm emmeans", "emmean", jnum(g, "emmean"), jnum(rf, "emmean"), 1e-10);
            check_num("lm emmeans", "SE", jnum(g, "SE"), jnum(rf, "SE"), 1e-8);
            check_num("lm emmeans", "df", jnum(g, "df"), jnum(rf, "df"), 0);
            check_num("lm emmeans", "lower", jnum(g, "lower_CL"), jnum(rf, "lower_CL"), 1e-8);
        }
        k = 0;
        cJSON_ArrayForEach(rf, jget(want, "pairwise_tukey")) {
            const cJSON *g = cJSON_GetArrayItem(jget(blk, "pairwise_tukey"), k++);
            assert_string_equal(jstr(g, "contrast"), jstr(rf, "contrast"));
            check_num("lm tukey", "estimate", jnum(g, "estimate"), jnum(rf, "estimate"), 1e-10);
            check_num("lm tukey", "lower", jnum(g, "lower_CL"), jnum(rf, "lower_CL"), 1e-6);
            check_num("lm tukey", "p", jnum(g, "p_value"), jnum(rf, "p_value"), 1e-5);
        }
        cJSON_Delete(j);
    } else {
        fprintf(stderr, "test_lm: %s not found, the factor model is skipped\n", path);
    }
    db_close(db);
}

/* BLUPs, fitted values and residuals: in the JSON and in fit_ranef / fit_obs, against lme4's
 * ranef(condVar = TRUE), fitted() and residuals(). */
static void test_obs_ranef(void **state)
{
    (void)state;
    sqlite3 *db = open_db("obs.db");
    import_path(db, "slope", SLOPE_CSV);
    fit_options o;
    fit_options_default(&o);
    o.store_obs = 1;
    fit_result *r = NULL;
    pl_err err;
    if (fit_run(db, "slope", "y ~ x + (1 + x | pitcher)", &o, &r, &err))
        fail_msg("%s", err.msg);
    const cJSON *want = jget(refs, "slope_REML_obs");
    assert_int_equal(r->nobs, 800);
    for (int i = 0; i < 5; i++) {
        check_num("obs", "fitted", r->obs_fitted[i], cJSON_GetArrayItem(jget(want, "fitted_head"), i)->valuedouble, 1e-5);
        check_scaled("obs", "residual", r->obs_y[i] - r->obs_fitted[i],
                     cJSON_GetArrayItem(jget(want, "resid_head"), i)->valuedouble, 1e-4, 1);
    }
    /* ranef rows: term-major, levels in order; reference rows 1, 2, 41, 80 (1-based) */
    assert_int_equal(r->nranef, 80);
    const int at[4] = {0, 1, 40, 79};
    for (int k = 0; k < 4; k++) {
        const cJSON *rf = cJSON_GetArrayItem(jget(want, "ranef"), k);
        const fit_ranef_row *b = &r->ranef[at[k]];
        assert_string_equal(b->grp, jstr(rf, "grpvar"));
        assert_string_equal(b->term, jstr(rf, "term"));
        assert_string_equal(b->level, jstr(rf, "level"));
        check_num("ranef", "condval", b->condval, jnum(rf, "condval"), 1e-3);
        check_num("ranef", "condsd", b->condsd, jnum(rf, "condsd"), 1e-3);
    }
    /* stored: the sum of squared residuals, the BLUP rows and the fit's summaries */
    char sql[256];
    snprintf(sql, sizeof sql, "SELECT sum(residual * residual), count(*), sum(abs(observed - fitted - residual)) "
                              "FROM fit_obs WHERE fit_id = %lld", r->id);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    check_num("obs", "sum sq resid", sqlite3_column_double(st, 0), jnum(want, "sum_sq_resid"), 1e-5);
    assert_int_equal(sqlite3_column_int(st, 1), 800);
    assert_true(sqlite3_column_double(st, 2) < 1e-9);
    sqlite3_finalize(st);
    snprintf(sql, sizeof sql, "SELECT (SELECT count(*) FROM fit_ranef WHERE fit_id = %lld), model, r2_marginal, "
                              "(SELECT icc FROM fit_icc WHERE fit_id = %lld AND factor = 'pitcher') FROM fit WHERE id = %lld",
             r->id, r->id, r->id);
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(st, 0), 80);
    assert_string_equal((const char *)sqlite3_column_text(st, 1), "lmm");
    check_num("stored", "R2", sqlite3_column_double(st, 2), r->r2_marginal, 1e-15);
    check_num("stored", "ICC", sqlite3_column_double(st, 3), r->icc[0].icc, 1e-15);
    sqlite3_finalize(st);
    fit_result_free(r);
    /* without store_obs no fit_obs rows */
    o.store_obs = 0;
    assert_int_equal(fit_run(db, "slope", "y ~ x + (1 | pitcher)", &o, &r, &err), PL_OK);
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit_obs WHERE fit_id = %lld", r->id);
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(st, 0), 0);
    sqlite3_finalize(st);
    fit_result_free(r);
    db_close(db);
}

/* emmeans at temp = 190 and emtrends of temp in cake's recipe x temp interaction, against
 * emmeans' emmeans(at = list(temp = 190)) and emtrends(~recipe, var = "temp"). */
static void test_at_trend(void **state)
{
    (void)state;
    char path[512];
    if (!tu_shared_path(path, sizeof path, "data/stats/cake.csv")) {
        fprintf(stderr, "skipping test_at_trend: %s not found\n", path);
        skip();
    }
    sqlite3 *db = open_db("at.db");
    import_path(db, "cake", path);
    fit_options o;
    fit_options_default(&o);
    stats_design_at at = {"temp", 190};
    o.at = &at;
    o.nat = 1;
    o.trend = "temp";
    fit_result *r = NULL;
    pl_err err;
    if (fit_run(db, "cake", "angle ~ recipe * temp + (1 | recipe_replicate)", &o, &r, &err))
        fail_msg("%s", err.msg);
    cJSON *j = result_json(r);
    fit_result_free(r);
    const cJSON *want = jget(refs, "cake_at_190"), *rf;
    const cJSON *blk = jget(cJSON_GetArrayItem(jget(j, "pairwise"), 0), "satterthwaite");
    int k = 0;
    cJSON_ArrayForEach(rf, jget(want, "emmeans")) {
        const cJSON *g = cJSON_GetArrayItem(jget(blk, "emmeans"), k++);
        assert_string_equal(jstr(g, "level"), jstr(rf, "level"));
        check_num("at", "emmean", jnum(g, "emmean"), jnum(rf, "emmean"), 1e-8);
        check_num("at", "SE", jnum(g, "SE"), jnum(rf, "SE"), 1e-6);
        check_num("at", "df", jnum(g, "df"), jnum(rf, "df"), 1e-5);
        check_num("at", "lower", jnum(g, "lower_CL"), jnum(rf, "lower_CL"), 1e-6);
    }
    k = 0;
    cJSON_ArrayForEach(rf, jget(want, "pairwise_tukey")) {
        const cJSON *g = cJSON_GetArrayItem(jget(blk, "pairwise_tukey"), k++);
        assert_string_equal(jstr(g, "contrast"), jstr(rf, "contrast"));
        check_scaled("at", "estimate", jnum(g, "estimate"), jnum(rf, "estimate"), 1e-8, jnum(rf, "SE"));
        check_scaled("at", "lower", jnum(g, "lower_CL"), jnum(rf, "lower_CL"), 1e-6, jnum(rf, "SE"));
        check_num("at", "p", jnum(g, "p_value"), jnum(rf, "p_value"), 1e-5);
    }
    k = 0;
    assert_string_equal(jstr(j, "trend_var"), "temp");
    cJSON_ArrayForEach(rf, jget(want, "trends")) {
        const cJSON *g = cJSON_GetArrayItem(jget(j, "trends"), k++);
        assert_non_null(g);
        assert_string_equal(jstr(g, "factor"), "recipe");
        assert_string_equal(jstr(g, "level"), jstr(rf, "level"));
        check_num("trend", "trend", jnum(g, "trend"), jnum(rf, "trend"), 1e-8);
        check_num("trend", "se", jnum(g, "se"), jnum(rf, "se"), 1e-6);
        check_num("trend", "df", jnum(g, "df"), jnum(rf, "df"), 1e-5);
        check_num("trend", "lower", jnum(g, "lower"), jnum(rf, "lower"), 1e-6);
        check_num("trend", "upper", jnum(g, "upper"), jnum(rf, "upper"), 1e-6);
    }
    assert_int_equal(k, cJSON_GetArraySize(jget(j, "trends")));
    cJSON_Delete(j);
    /* without a factor: one "overall" row, which is the coefficient itself (grid rows at x = 1
     * and x = 0 differ by the unit vector of x) */
    import_path(db, "slope", SLOPE_CSV);
    fit_options o2;
    fit_options_default(&o2);
    o2.trend = "x";
    if (fit_run(db, "slope", "y ~ x + (1 | pitcher)", &o2, &r, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(r->ntrends, 1);
    assert_null(r->trends[0].factor);
    assert_string_equal(r->trends[0].level, "overall");
    const fit_coef *cx = &r->inference[0].coef[1];
    check_num("trend overall", "estimate", r->trends[0].trend, cx->estimate, 1e-12);
    check_num("trend overall", "se", r->trends[0].se, cx->std_error, 1e-12);
    check_num("trend overall", "df", r->trends[0].df, cx->df, 1e-9);
    fit_result_free(r);
    r = NULL;
    /* a name that is no plain numeric term, or that also sits inside I(), is refused */
    at.name = "recipe";
    o.trend = NULL;
    assert_int_equal(fit_run(db, "cake", "angle ~ recipe * temp + (1 | recipe_replicate)", &o, &r, &err), PL_EUSAGE);
    assert_non_null(strstr(err.msg, "recipe is not a numeric variable"));
    at.name = "temp";
    assert_int_equal(fit_run(db, "cake", "angle ~ recipe + temp + I(temp^2) + (1 | recipe_replicate)", &o, &r, &err),
                     PL_EUSAGE);
    assert_non_null(strstr(err.msg, "I(temp^2)"));
    assert_null(r);
    db_close(db);
}

/* Profile intervals against lme4's confint(method = "profile", oldNames = FALSE): lme4
 * interpolates its profile with splines, so the limits agree to about 1e-4 of the interval's
 * width.  At the estimates the profiled fixed-effect deviance is the ML deviance. */
static void check_profile(sqlite3 *db, const char *view, const char *text, int reml, const char *id)
{
    fit_options o;
    fit_options_default(&o);
    o.reml = reml;
    o.confint = FIT_CI_PROFILE;
    fit_result *r = NULL;
    pl_err err;
    if (fit_run(db, view, text, &o, &r, &err))
        fail_msg("%s: %s", text, err.msg);
    const cJSON *want = jget(jget(refs, "confint_profile"), id), *rf;
    size_t k = 0;
    cJSON_ArrayForEach(rf, want) {
        assert_true(k < r->nconfint);
        const fit_ci *c = &r->confint[k++];
        assert_string_equal(c->term, jstr(rf, "term"));
        assert_string_equal(c->method, "profile");
        double width = jnum(rf, "upper") - jnum(rf, "lower");
        check_scaled(id, "profile lower", c->lower, jnum(rf, "lower"), 2e-4, width);
        check_scaled(id, "profile upper", c->upper, jnum(rf, "upper"), 2e-4, width);
    }
    assert_int_equal(k, r->nconfint);
    fit_result_free(r);
}

static void test_profile(void **state)
{
    (void)state;
    sqlite3 *db = open_db("profile.db");
    import_path(db, "slope", SLOPE_CSV);
    check_profile(db, "slope", "y ~ x + (1 | pitcher)", 0, "int_ML");
    check_profile(db, "slope", "y ~ x + (1 + x | pitcher)", 1, "slope_REML");
    check_profile(db, "slope", "y ~ x + (1 | pitcher) + (0 + x | pitcher)", 0, "uncorr_ML");
    char path[512];
    if (tu_shared_path(path, sizeof path, "data/stats/sleepstudy.csv")) {
        import_path(db, "sleep", path);
        check_profile(db, "sleep", "Reaction ~ Days + (Days | Subject)", 1, "sleep_slope_REML");
    } else {
        fprintf(stderr, "test_profile: %s not found, sleepstudy's intervals are not checked\n", path);
    }
    /* a linear model has no profile intervals here */
    fit_options o;
    fit_options_default(&o);
    o.confint = FIT_CI_PROFILE;
    fit_result *r = NULL;
    pl_err err;
    assert_int_equal(fit_run(db, "slope", "y ~ x", &o, &r, &err), PL_EUNSUPPORTED);
    assert_null(r);
    db_close(db);
}

/* The profiled deviance of a fixed effect at (theta-hat, beta-hat) is the ML deviance, and
 * it grows as (b - beta)^2 / var(beta) at fixed theta (closed form of lmm.h). */
static void test_profile_fixed_closed_form(void **state)
{
    (void)state;
    slope_table t;
    table_read_csv(&t);
    stats_design_frame fr = {t.n, t.ncol, t.cols};
    stats_lmm_options lo;
    stats_lmm_options_default(&lo);
    lo.reml = 0;
    stats_lmm_fit *fit = NULL;
    stats_lmm_error le;
    assert_int_equal(stats_lmm_fit_formula("y ~ x + (1 + x | pitcher)", &fr, &lo, &fit, &le), STATS_LMM_OK);
    double dev;
    for (size_t j = 0; j < 2; j++) {
        assert_int_equal(stats_lmm_profile_fixed_at(fit, stats_lmm_theta(fit), j, stats_lmm_beta(fit)[j], &dev), STATS_LMM_OK);
        check_num("profile", "deviance at the estimate", dev, stats_lmm_criterion(fit), 1e-11);
        double se = stats_lmm_se(fit, j), n = (double)stats_lmm_n(fit);
        assert_int_equal(stats_lmm_profile_fixed_at(fit, stats_lmm_theta(fit), j, stats_lmm_beta(fit)[j] + 2 * se, &dev), STATS_LMM_OK);
        /* sigma^2 re-profiled: dev = dev0 + n log(1 + (2 se)^2 / (se^2 n)) = dev0 + n log(1 + 4 / n) */
        check_num("profile", "deviance 2 SE away", dev, stats_lmm_criterion(fit) + n * log1p(4 / n), 1e-10);
    }
    stats_lmm_free(fit);
    table_free_csv(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_slopes),
        cmocka_unit_test(test_decompose),
        cmocka_unit_test(test_lrt),
        cmocka_unit_test(test_adjust),
        cmocka_unit_test(test_lm),
        cmocka_unit_test(test_obs_ranef),
        cmocka_unit_test(test_at_trend),
        cmocka_unit_test(test_profile),
        cmocka_unit_test(test_profile_fixed_closed_form),
    };
    gsl_set_error_handler_off(); /* as main.c: the modules report GSL's failures themselves */
    return cmocka_run_group_tests(tests, setup, teardown);
}
