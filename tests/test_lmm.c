/* test_lmm.c - the mixed-model fitter against lme4 (the .ref.json files of ../shared/data/stats, whose
 * README gives the tolerances used here), its deviance components step by step
 * (devcomp_cmp at lme4's theta), the lmerTest-style varpar interface, every error path,
 * and (with PITCHLAB_BIG=1) a 633,500-row random-intercept problem.
 *
 * Expected values come from the reference files, from a closed-form random-intercept
 * likelihood written here independently of lmm.c, and from the generating parameters of
 * the simulated data. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <cJSON.h>

#include "stats/lmm.h"
#include "stats_fixture.h"
#include "testutil.h"

/* ---- comparisons ------------------------------------------------------------------- */

static int g_failures;

static void check_rel(const char *model, const char *what, double got, double want, double tol)
{
    double den = fabs(want) > 1e-300 ? fabs(want) : 1.0;
    double rel = fabs(got - want) / den;
    if (!(rel <= tol) && !(fabs(got - want) <= tol * 1e-3)) {
        fprintf(stderr, "FAIL %s %s: got %.17g want %.17g (rel %.3g > %.1g)\n", model, what,
                got, want, rel, tol);
        g_failures++;
    }
}

static void check_abs(const char *model, const char *what, double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        fprintf(stderr, "FAIL %s %s: got %.17g want %.17g (abs %.3g > %.1g)\n", model, what,
                got, want, fabs(got - want), tol);
        g_failures++;
    }
}

static void check_str(const char *model, const char *what, const char *got, const char *want)
{
    if (!got || !want || strcmp(got, want) != 0) {
        fprintf(stderr, "FAIL %s %s: got '%s' want '%s'\n", model, what, got ? got : "(null)",
                want ? want : "(null)");
        g_failures++;
    }
}

/* Fixed effects, SEs and the VarCorr table against a block with `fixef[]` and a varcorr
 * table; names checked unless names == 0 (the nested-formula variant renames a term). */
static void compare_estimates(const char *id, const stats_lmm_fit *fit, const cJSON *fixef,
                              const cJSON *vctable, double tol_fe, double tol_vc, int names)
{
    size_t p = stats_lmm_p(fit);
    assert_int_equal((size_t)cJSON_GetArraySize(fixef), p);
    for (size_t j = 0; j < p; j++) {
        const cJSON *fe = cJSON_GetArrayItem(fixef, (int)j);
        char what[96];
        check_str(id, "fixef term", stats_lmm_fixef_name(fit, j),
                  cJSON_GetStringValue(jget(fe, "term")));
        snprintf(what, sizeof what, "beta[%zu]", j);
        check_rel(id, what, stats_lmm_beta(fit)[j], jnum(fe, "estimate"), tol_fe);
        snprintf(what, sizeof what, "se[%zu]", j);
        check_rel(id, what, stats_lmm_se(fit, j), jnum(fe, "std_error"), tol_fe);
    }
    assert_int_equal((size_t)cJSON_GetArraySize(vctable), stats_lmm_nvarcorr(fit));
    for (size_t i = 0; i < stats_lmm_nvarcorr(fit); i++) {
        const cJSON *row = cJSON_GetArrayItem(vctable, (int)i);
        stats_lmm_varcorr_row vr;
        assert_int_equal(stats_lmm_varcorr(fit, i, &vr), 0);
        char what[96];
        if (names) {
            check_str(id, "varcorr grp", vr.grp, cJSON_GetStringValue(jget(row, "grp")));
            const cJSON *v1 = jget(row, "var1"), *v2 = jget(row, "var2");
            if (cJSON_IsNull(v1)) assert_null(vr.var1);
            else check_str(id, "varcorr var1", vr.var1, cJSON_GetStringValue(v1));
            if (cJSON_IsNull(v2)) assert_null(vr.var2);
            else check_str(id, "varcorr var2", vr.var2, cJSON_GetStringValue(v2));
        }
        double want = jnum(row, "vcov");
        snprintf(what, sizeof what, "varcorr[%zu].vcov", i);
        if (want == 0) check_abs(id, what, vr.vcov, 0, 1e-12);
        else check_rel(id, what, vr.vcov, want, tol_vc);
        snprintf(what, sizeof what, "varcorr[%zu].sdcor", i);
        want = jnum(row, "sdcor");
        if (want == 0) check_abs(id, what, vr.sdcor, 0, 1e-12);
        else check_rel(id, what, vr.sdcor, want, tol_vc);
    }
}

static int is_slope_model(const char *id)
{
    return strstr(id, "slope") || strstr(id, "uncorr");
}

/* One model record: fit (with `formula_text`, or the record's own formula when NULL). */
static void check_model(const cJSON *m, const stats_design_frame *fr, const char *formula_text)
{
    const char *id = cJSON_GetStringValue(jget(m, "id"));
    const char *ftext = formula_text ? formula_text : cJSON_GetStringValue(jget(m, "formula"));
    int reml = cJSON_IsTrue(jget(m, "REML"));
    int names = formula_text == NULL;
    stats_lmm_options opt;
    stats_lmm_options_default(&opt);
    opt.reml = reml;
    stats_lmm_fit *fit = NULL;
    stats_lmm_error err;
    int rc = stats_lmm_fit_formula(ftext, fr, &opt, &fit, &err);
    if (rc) fprintf(stderr, "%s: %s (%s)\n", id, stats_lmm_strerror(rc), err.msg);
    assert_int_equal(rc, STATS_LMM_OK);
    assert_int_equal(stats_lmm_reml(fit), reml);
    const cJSON *tight = jget(m, "tight_refit");
    double crit_ref = jnum(m, reml ? "REMLcrit" : "deviance_ML");
    double crit_tight = jnum(tight, "objective");
    double crit = stats_lmm_criterion(fit);
    int slope = is_slope_model(id);
    int use_tight = strcmp(id, "orth_slope_ML") == 0;
    fprintf(stderr, "  %-18s %-6s crit %.10f  lme4 %+.3e  tight %+.3e  iter %zu eval %zu%s\n",
            id, formula_text ? "alt" : "", crit, crit - crit_ref, crit - crit_tight,
            stats_lmm_convergence_info(fit)->iterations, stats_lmm_convergence_info(fit)->evaluations,
            crit < crit_ref - 1e-10 ? "  (lower than lme4's: compared with tight_refit)" : "");
    /* README: where the criterion is below lme4's, lme4 stopped early; the tight refit is
     * then the reference for everything. */
    if (crit < crit_ref - 1e-10) use_tight = 1;
    if (!use_tight) {
        check_abs(id, "criterion vs lme4", crit, crit_ref, 1e-6);
        compare_estimates(id, fit, jget(m, "fixef"), jget(jget(m, "varcorr"), "table"), 1e-6,
                          slope ? 1e-3 : 1e-4, names);
        check_abs(id, "logLik", stats_lmm_loglik(fit), jnum(m, "logLik"), 1e-6);
        check_abs(id, "AIC", stats_lmm_aic(fit), jnum(m, "AIC"), 1e-6);
        check_abs(id, "BIC", stats_lmm_bic(fit), jnum(m, "BIC"), 1e-6);
    }
    /* Against the tight refit: 1e-6 throughout. */
    check_abs(id, "criterion vs tight", crit, crit_tight, 1e-6);
    assert_true(crit <= crit_tight + 1e-7);
    compare_estimates(id, fit, jget(tight, "fixef"), jget(tight, "varcorr_table"), 1e-6, 1e-6,
                      names);
    check_rel(id, "sigma vs tight", stats_lmm_sigma(fit), jnum(tight, "sigma"), 1e-6);
    const cJSON *tth = jget(tight, "theta");
    assert_int_equal((size_t)cJSON_GetArraySize(tth), stats_lmm_ntheta(fit));
    for (size_t i = 0; i < stats_lmm_ntheta(fit); i++) {
        char what[64];
        snprintf(what, sizeof what, "theta[%zu] vs tight", i);
        double want = cJSON_GetArrayItem(tth, (int)i)->valuedouble;
        if (fabs(want) < 1e-3) check_abs(id, what, stats_lmm_theta(fit)[i], want, 1e-6);
        else check_rel(id, what, stats_lmm_theta(fit)[i], want, 1e-6);
    }
    check_abs(id, "logLik vs tight", stats_lmm_loglik(fit), jnum(tight, "logLik"), 1e-6);
    check_abs(id, "AIC vs tight", stats_lmm_aic(fit), jnum(tight, "AIC"), 1e-6);
    check_abs(id, "BIC vs tight", stats_lmm_bic(fit), jnum(tight, "BIC"), 1e-6);

    /* Counts, names, flags. */
    assert_int_equal(stats_lmm_n(fit), (size_t)jnum(m, "nobs"));
    assert_int_equal(stats_lmm_loglik_df(fit), (size_t)jnum(m, "logLik_df"));
    assert_int_equal(stats_lmm_singular(fit), cJSON_IsTrue(jget(m, "singular")));
    assert_true(stats_lmm_convergence_info(fit)->converged);
    const cJSON *ng = jget(m, "ngroups");
    if (names) {
        assert_int_equal(stats_lmm_ngroupfactors(fit), (size_t)cJSON_GetArraySize(ng));
        for (size_t g = 0; g < stats_lmm_ngroupfactors(fit); g++) {
            const cJSON *e = cJSON_GetObjectItemCaseSensitive(ng, stats_lmm_groupfactor_name(fit, g));
            assert_non_null(e);
            assert_int_equal(stats_lmm_groupfactor_nlevels(fit, g), (size_t)e->valuedouble);
        }
        const cJSON *tn = jget(m, "theta_names"), *tl = jget(m, "theta_lower");
        for (size_t i = 0; i < stats_lmm_ntheta(fit); i++) {
            check_str(id, "theta name", stats_lmm_theta_name(fit, i),
                      cJSON_GetStringValue(cJSON_GetArrayItem(tn, (int)i)));
            double lo = cJSON_GetArrayItem(tl, (int)i)->valuedouble;
            if (cJSON_IsNumber(cJSON_GetArrayItem(tl, (int)i)) && lo == 0)
                assert_true(stats_lmm_theta_lower(fit, i) == 0);
            else
                assert_true(isinf(stats_lmm_theta_lower(fit, i)));
        }
    }

    /* Deviance components at lme4's own theta: the profiled deviance step by step. */
    const cJSON *th = jget(m, "theta"), *dc = jget(m, "devcomp_cmp");
    size_t nt = stats_lmm_ntheta(fit);
    double *theta = calloc(nt + 1, sizeof *theta);
    for (size_t i = 0; i < nt; i++) theta[i] = cJSON_GetArrayItem(th, (int)i)->valuedouble;
    stats_lmm_devcomp comp;
    assert_int_equal(stats_lmm_devcomp_at(fit, theta, &comp), 0);
    check_rel(id, "ldL2", comp.ldL2, jnum(dc, "ldL2"), 1e-9);
    check_rel(id, "ldRX2", comp.ldRX2, jnum(dc, "ldRX2"), 1e-9);
    check_rel(id, "wrss", comp.wrss, jnum(dc, "wrss"), 1e-9);
    check_rel(id, "ussq", comp.ussq, jnum(dc, "ussq"), 1e-8);
    check_rel(id, "pwrss", comp.pwrss, jnum(dc, "pwrss"), 1e-9);
    check_rel(id, "wrss + ussq", comp.wrss + comp.ussq, comp.pwrss, 1e-9);
    check_rel(id, "sigmaML", comp.sigma_ml, jnum(dc, "sigmaML"), 1e-9);
    check_rel(id, "sigmaREML", comp.sigma_reml, jnum(dc, "sigmaREML"), 1e-9);
    check_abs(id, "criterion at lme4 theta", comp.crit, crit_ref, 1e-8);

    /* The varpar interface at the optimum reproduces the criterion and vcov. */
    size_t nv = stats_lmm_nvarpar(fit);
    assert_int_equal(nv, nt + 1);
    double *vp = calloc(nv, sizeof *vp);
    assert_int_equal(stats_lmm_varpar(fit, vp), 0);
    double dev;
    assert_int_equal(stats_lmm_devfun_varpar(fit, vp, &dev), 0);
    check_abs(id, "devfun_varpar at optimum", dev, crit, 1e-8);
    size_t p = stats_lmm_p(fit);
    double *V = calloc(p * p, sizeof *V);
    assert_int_equal(stats_lmm_vcov_varpar(fit, vp, V), 0);
    for (size_t a = 0; a < p * p; a++) check_rel(id, "vcov_varpar", V[a], stats_lmm_vcov(fit)[a], 1e-10);
    /* Off the optimum, devfun_varpar is the unprofiled deviance: at lme4's theta with
     * sigma from the same components it equals lme4's criterion. */
    theta[nt] = reml ? comp.sigma_reml : comp.sigma_ml;
    assert_int_equal(stats_lmm_devfun_varpar(fit, theta, &dev), 0);
    check_abs(id, "devfun_varpar at lme4 theta", dev, crit_ref, 1e-8);
    /* and a different sigma raises it (sigma is optimal for the profile). */
    theta[nt] *= 1.1;
    double dev2;
    assert_int_equal(stats_lmm_devfun_varpar(fit, theta, &dev2), 0);
    assert_true(dev2 > dev);

    /* Conditional modes against lme4's ranef (same theta up to lme4's optimizer
     * tolerance, hence the looser bound). */
    if (names) {
        const cJSON *rf = jget(m, "ranef");
        double scale = 0;
        for (int i = 0; i < cJSON_GetArraySize(rf); i++)
            scale = fmax(scale, fabs(jnum(cJSON_GetArrayItem(rf, i), "condval")));
        for (int i = 0; i < cJSON_GetArraySize(rf); i++) {
            const cJSON *e = cJSON_GetArrayItem(rf, i);
            const char *grp = cJSON_GetStringValue(jget(e, "grpvar"));
            const char *term = cJSON_GetStringValue(jget(e, "term"));
            const char *lev = cJSON_GetStringValue(jget(e, "level"));
            int found = 0;
            for (size_t r = 0; r < stats_lmm_nre(fit) && !found; r++) {
                if (strcmp(stats_lmm_re_group(fit, r), grp) != 0) continue;
                for (size_t j = 0; j < stats_lmm_re_k(fit, r) && !found; j++) {
                    if (strcmp(stats_lmm_re_colname(fit, r, j), term) != 0) continue;
                    for (size_t l = 0; l < stats_lmm_re_nlevels(fit, r); l++) {
                        if (strcmp(stats_lmm_re_level(fit, r, l), lev) != 0) continue;
                        double cv, cs;
                        assert_int_equal(stats_lmm_ranef(fit, r, l, j, &cv, &cs), 0);
                        /* orth_slope_ML: lme4's theta is 2.6e-3 from the optimum. */
                        double tol = strcmp(id, "orth_slope_ML") == 0 ? 1e-2
                                   : slope || use_tight ? 1e-3 : 1e-5;
                        check_abs(id, "ranef condval", cv, jnum(e, "condval"), tol * scale);
                        check_rel(id, "ranef condsd", cs, jnum(e, "condsd"), tol);
                        found = 1;
                        break;
                    }
                }
            }
            if (!found) {
                fprintf(stderr, "FAIL %s ranef %s/%s/%s not found\n", id, grp, term, lev);
                g_failures++;
            }
        }
    }
    free(theta);
    free(vp);
    free(V);
    stats_lmm_free(fit);
}

/* An equivalent formula to fit beside a record: the same model written another way. */
typedef struct alt_formula { const char *id, *formula; } alt_formula;

static const alt_formula alternatives[] = {
    {"pastes_REML", "strength ~ 1 + (1 | batch/cask)"},
    {"pastes_ML", "strength ~ 1 + (1 | batch/cask)"},
    /* grouping by an interaction instead of the precomputed recipe_replicate column */
    {"cake_add_REML", "angle ~ recipe + temp + (1 | recipe:replicate)"},
    {"cake_int_ML", "angle ~ recipe * temp + (1 | recipe:replicate)"},
    /* R's term algebra: "+ 0 + 1" drops and restores the intercept, the same model */
    {"sim_lean_REML", "elbow_varus_moment_nm ~ trunk_lean_deg + (1 | pitcher_id) + 0 + 1"},
};

static void run_dataset(const char *stem)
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
    g_failures = 0;
    const cJSON *models = jget(ref, "models");
    for (int i = 0; i < cJSON_GetArraySize(models); i++) {
        const cJSON *m = cJSON_GetArrayItem(models, i);
        check_model(m, &fr, NULL);
        const char *id = cJSON_GetStringValue(jget(m, "id"));
        for (size_t k = 0; k < sizeof alternatives / sizeof alternatives[0]; k++)
            if (strcmp(alternatives[k].id, id) == 0) check_model(m, &fr, alternatives[k].formula);
    }
    table_free(&t);
    cJSON_Delete(ref);
    assert_int_equal(g_failures, 0);
}

static void test_sleepstudy(void **state) { (void)state; run_dataset("sleepstudy"); }
static void test_dyestuff(void **state) { (void)state; run_dataset("dyestuff"); }
static void test_dyestuff2(void **state) { (void)state; run_dataset("dyestuff2"); }
static void test_penicillin(void **state) { (void)state; run_dataset("penicillin"); }
static void test_pastes(void **state)
{
    (void)state;
    run_dataset("pastes");
}
static void test_cake(void **state) { (void)state; run_dataset("cake"); }
static void test_orthodont(void **state) { (void)state; run_dataset("orthodont"); }
static void test_ergostool(void **state) { (void)state; run_dataset("ergostool"); }
static void test_sim_cohort(void **state) { (void)state; run_dataset("sim_cohort_6335"); }

/* Dyestuff2 is a boundary fit: theta must be exactly 0, not merely small. */
static void test_boundary_exact(void **state)
{
    (void)state;
    char path[512];
    TU_REQUIRE_SHARED(path, "data/stats/dyestuff2.ref.json");
    cJSON *ref = json_read(path);
    TU_REQUIRE_SHARED(path, "data/stats/dyestuff2.csv");
    table t;
    table_read(&t, path, jget(ref, "columns"));
    stats_design_frame fr = {t.n, t.ncol, t.cols};
    for (int reml = 0; reml <= 1; reml++) {
        stats_lmm_options o;
        stats_lmm_options_default(&o);
        o.reml = reml;
        stats_lmm_fit *fit;
        assert_int_equal(stats_lmm_fit_formula("Yield ~ 1 + (1 | Batch)", &fr, &o, &fit, NULL), 0);
        assert_true(stats_lmm_theta(fit)[0] == 0.0);
        assert_true(stats_lmm_singular(fit));
        stats_lmm_varcorr_row vr;
        assert_int_equal(stats_lmm_varcorr(fit, 0, &vr), 0);
        assert_true(vr.vcov == 0.0);
        stats_lmm_free(fit);
    }
    table_free(&t);
    cJSON_Delete(ref);
}

/* ---- an independent random-intercept likelihood ------------------------------------- */

/* REML / ML criterion of y = X b + u_g + e with u_g ~ N(0, s2 th^2), by Sherman-Morrison
 * per group and the GLS estimate, profiled over s2: written from the textbook formulas,
 * sharing nothing with lmm.c. */
static double ri_criterion(size_t n, size_t p, const double *X, const double *y,
                           const size_t *g, size_t ng, double th, int reml)
{
    double t2 = th * th;
    double *cnt = calloc(ng, sizeof *cnt), *sy = calloc(ng, sizeof *sy);
    double *sx = calloc(ng * p, sizeof *sx);
    double *A = calloc(p * p, sizeof *A), *bv = calloc(p, sizeof *bv), *beta = calloc(p, sizeof *beta);
    double yy = 0;
    for (size_t i = 0; i < n; i++) {
        cnt[g[i]] += 1;
        sy[g[i]] += y[i];
        for (size_t j = 0; j < p; j++) sx[g[i] * p + j] += X[i * p + j];
        yy += y[i] * y[i];
        for (size_t j = 0; j < p; j++) {
            bv[j] += X[i * p + j] * y[i];
            for (size_t k = 0; k < p; k++) A[j * p + k] += X[i * p + j] * X[i * p + k];
        }
    }
    /* V/s2 = I + t2 J per group: inverse I - t2/(1 + t2 n_g) J; log det = log(1 + t2 n_g) */
    double logdet = 0;
    for (size_t k = 0; k < ng; k++) {
        double c = t2 / (1 + t2 * cnt[k]);
        logdet += log(1 + t2 * cnt[k]);
        yy -= c * sy[k] * sy[k];
        for (size_t j = 0; j < p; j++) {
            bv[j] -= c * sx[k * p + j] * sy[k];
            for (size_t l = 0; l < p; l++) A[j * p + l] -= c * sx[k * p + j] * sx[k * p + l];
        }
    }
    /* Gauss-Jordan on A beta = bv, with log det A on the way. */
    double ldA = 0;
    double *M = calloc(p * (p + 1), sizeof *M);
    for (size_t j = 0; j < p; j++) {
        for (size_t l = 0; l < p; l++) M[j * (p + 1) + l] = A[j * p + l];
        M[j * (p + 1) + p] = bv[j];
    }
    for (size_t c = 0; c < p; c++) {
        double piv = M[c * (p + 1) + c];
        ldA += log(fabs(piv));
        for (size_t r = 0; r < p; r++) {
            if (r == c) continue;
            double fct = M[r * (p + 1) + c] / piv;
            for (size_t l = c; l <= p; l++) M[r * (p + 1) + l] -= fct * M[c * (p + 1) + l];
        }
    }
    for (size_t j = 0; j < p; j++) beta[j] = M[j * (p + 1) + p] / M[j * (p + 1) + j];
    double rss = yy;
    for (size_t j = 0; j < p; j++) rss -= beta[j] * bv[j];
    double two_pi = 2 * M_PI, res;
    if (reml) {
        double nmp = (double)(n - p);
        res = logdet + ldA + nmp * (1 + log(two_pi * rss / nmp));
    } else {
        res = logdet + (double)n * (1 + log(two_pi * rss / (double)n));
    }
    free(cnt); free(sy); free(sx); free(A); free(bv); free(beta); free(M);
    return res;
}

/* xorshift64* and Box-Muller: reproducible normal variates for generated cohorts. */
typedef struct rng { uint64_t s; int have; double spare; } rng;
static double rng_unif(rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return ((double)((r->s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
}
static double rng_norm(rng *r)
{
    if (r->have) {
        r->have = 0;
        return r->spare;
    }
    double u = rng_unif(r), v = rng_unif(r), rad = sqrt(-2 * log(u));
    r->spare = rad * sin(2 * M_PI * v);
    r->have = 1;
    return rad * cos(2 * M_PI * v);
}

typedef struct cohort {
    size_t n;
    char **pid;
    char *pidbuf;
    double *lean, *moment;
    const char **type, **session;
    stats_design_column cols[5];
} cohort;

/* pitchers x 35 pitches, 5 types, truth as the 6,335-row fixture's README gives it. */
static void cohort_make(cohort *c, size_t pitchers, uint64_t seed)
{
    static const char *types[5] = {"FF", "SI", "SL", "CU", "CH"};
    static const double eff[5] = {0, -1.8, -4.2, -6.5, -9.0}, shift[5] = {0, 0, 1, 2.5, -1};
    rng r = {seed, 0, 0};
    size_t n = pitchers * 35;
    c->n = n;
    c->pid = malloc(n * sizeof *c->pid);
    c->pidbuf = malloc(pitchers * 24);
    c->lean = malloc(n * sizeof *c->lean);
    c->moment = malloc(n * sizeof *c->moment);
    c->type = malloc(n * sizeof *c->type);
    c->session = malloc(n * sizeof *c->session);
    size_t i = 0;
    for (size_t k = 0; k < pitchers; k++) {
        snprintf(c->pidbuf + k * 24, 24, "P%06zu", k + 1);
        double mean = 20 + 7 * rng_norm(&r), u = 11 * rng_norm(&r);
        for (size_t t = 0; t < 5; t++)
            for (size_t j = 0; j < 7; j++, i++) {
                c->pid[i] = c->pidbuf + k * 24;
                c->type[i] = types[t];
                c->session[i] = t < 3 ? "day1" : "day2";
                c->lean[i] = mean + shift[t] + 3 * rng_norm(&r);
                c->moment[i] = 90 + eff[t] + 0.45 * c->lean[i] + u + 6.5 * rng_norm(&r);
            }
    }
    static const char *const levels[5] = {"FF", "SI", "SL", "CU", "CH"};
    c->cols[0] = (stats_design_column){"pitcher", STATS_DESIGN_TEXT, NULL, (const char *const *)c->pid, NULL, 0};
    c->cols[1] = (stats_design_column){"pitch_type", STATS_DESIGN_TEXT, NULL, c->type, levels, 5};
    c->cols[2] = (stats_design_column){"trunk_lean", STATS_DESIGN_NUMERIC, c->lean, NULL, NULL, 0};
    c->cols[3] = (stats_design_column){"moment", STATS_DESIGN_NUMERIC, c->moment, NULL, NULL, 0};
    c->cols[4] = (stats_design_column){"session", STATS_DESIGN_TEXT, NULL, c->session, NULL, 0};
}

static void cohort_free(cohort *c)
{
    free(c->pid);
    free(c->pidbuf);
    free(c->lean);
    free(c->moment);
    free(c->type);
    free(c->session);
}

/* A generated cohort: criterion at several theta equals the independent formula; the
 * optimum is a stationary point of it; estimates near the truth. */
static void check_cohort(size_t pitchers, uint64_t seed)
{
    cohort c;
    cohort_make(&c, pitchers, seed);
    stats_design_frame fr = {c.n, 5, c.cols};
    for (int reml = 0; reml <= 1; reml++) {
        stats_lmm_options o;
        stats_lmm_options_default(&o);
        o.reml = reml;
        stats_lmm_fit *fit;
        stats_lmm_error err;
        int rc = stats_lmm_fit_formula("moment ~ pitch_type + I(trunk_lean/10) + (1 | pitcher)", &fr,
                                 &o, &fit, &err);
        if (rc) fprintf(stderr, "%s\n", err.msg);
        assert_int_equal(rc, 0);
        assert_string_equal(stats_lmm_fixef_name(fit, 5), "I(trunk_lean/10)");
        assert_string_equal(stats_lmm_fixef_name(fit, 1), "pitch_typeSI");
        size_t n = stats_lmm_n(fit), p = stats_lmm_p(fit);
        const size_t *g = stats_lmm_re_index(fit, 0);
        double th = stats_lmm_theta(fit)[0];
        for (int k = -1; k <= 1; k++) {
            double t = th * (1 + 0.2 * k);
            stats_lmm_devcomp dc;
            assert_int_equal(stats_lmm_devcomp_at(fit, &t, &dc), 0);
            double want = ri_criterion(n, p, stats_lmm_X(fit), stats_lmm_y(fit), g, stats_lmm_re_nlevels(fit, 0), t, reml);
            check_abs("cohort", "criterion vs closed form", dc.crit, want, 1e-9 * fabs(want));
        }
        /* stationary: the closed form does not decrease on either side */
        double c0 = ri_criterion(n, p, stats_lmm_X(fit), stats_lmm_y(fit), g, stats_lmm_re_nlevels(fit, 0), th, reml);
        double cp = ri_criterion(n, p, stats_lmm_X(fit), stats_lmm_y(fit), g, stats_lmm_re_nlevels(fit, 0), th * (1 + 1e-4), reml);
        double cm = ri_criterion(n, p, stats_lmm_X(fit), stats_lmm_y(fit), g, stats_lmm_re_nlevels(fit, 0), th * (1 - 1e-4), reml);
        assert_true(cp >= c0 - 1e-9 * fabs(c0) && cm >= c0 - 1e-9 * fabs(c0));
        /* truth: slope 4.5 per 10 deg, pitcher SD 11, residual SD 6.5 */
        double se = stats_lmm_se(fit, 5);
        assert_true(fabs(stats_lmm_beta(fit)[5] - 4.5) < 5 * se);
        assert_true(fabs(stats_lmm_sigma(fit) - 6.5) < 0.05 * 6.5);
        stats_lmm_varcorr_row vr;
        assert_int_equal(stats_lmm_varcorr(fit, 0, &vr), 0);
        assert_true(fabs(vr.sdcor - 11) < (pitchers > 1000 ? 0.05 : 0.3) * 11);
        assert_true(stats_lmm_convergence_info(fit)->converged);
        stats_lmm_free(fit);
    }
    cohort_free(&c);
}

static void test_generated_cohort(void **state)
{
    (void)state;
    check_cohort(181, 20250601);
}

/* 100x the fixture: 18,100 pitchers, 633,500 rows.  A group of its own that main() runs
 * only with PITCHLAB_BIG=1 (minutes under the sanitizers), so that the default run neither
 * spends them nor counts a skip. */
static void test_big_cohort(void **state)
{
    (void)state;
    check_cohort(18100, 777);
    /* and a random slope on the same scale: converges to a (bound-constrained) local
     * minimum; the generating model has no slope variance, so it is small. */
    cohort c;
    cohort_make(&c, 18100, 778);
    stats_design_frame fr = {c.n, 5, c.cols};
    stats_lmm_fit *fit;
    stats_lmm_error err;
    int rc = stats_lmm_fit_formula("moment ~ pitch_type + trunk_lean + (trunk_lean | pitcher)", &fr,
                             NULL, &fit, &err);
    if (rc) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(rc, 0);
    assert_true(stats_lmm_convergence_info(fit)->converged);
    size_t nt = stats_lmm_ntheta(fit);
    assert_int_equal(nt, 3);
    for (size_t i = 0; i < nt; i++)
        for (int sg = -1; sg <= 1; sg += 2) {
            double t[3];
            memcpy(t, stats_lmm_theta(fit), sizeof t);
            t[i] += sg * 1e-3 * fmax(fabs(t[i]), 0.05);
            if (t[i] < stats_lmm_theta_lower(fit, i)) continue;
            stats_lmm_devcomp dc;
            assert_int_equal(stats_lmm_devcomp_at(fit, t, &dc), 0);
            assert_true(dc.crit >= stats_lmm_criterion(fit) - 1e-10 * fabs(stats_lmm_criterion(fit)));
        }
    assert_true(stats_lmm_re_sigma(fit, 0)[3] < 0.01); /* slope variance (Nm/deg)^2 */
    assert_true(fabs(stats_lmm_beta(fit)[5] - 0.45) < 5 * stats_lmm_se(fit, 5));
    stats_lmm_free(fit);
    /* sessions nested in pitchers: 36,200 + 18,100 random effects, the second factor in the
     * envelope (block diagonal), never a dense 18,100^2 matrix; no session variance in
     * the generating model, pitcher SD 11 */
    rc = stats_lmm_fit_formula("moment ~ pitch_type + trunk_lean + (1 | pitcher/session)", &fr, NULL,
                         &fit, &err);
    if (rc) fprintf(stderr, "%s\n", err.msg);
    assert_int_equal(rc, 0);
    assert_string_equal(stats_lmm_re_group(fit, 0), "session:pitcher");
    assert_int_equal(stats_lmm_re_nlevels(fit, 0), 36200);
    assert_true(stats_lmm_convergence_info(fit)->converged);
    stats_lmm_varcorr_row vr;
    assert_int_equal(stats_lmm_varcorr(fit, 1, &vr), 0);
    assert_string_equal(vr.grp, "pitcher");
    assert_true(fabs(vr.sdcor - 11) < 0.05 * 11);
    assert_int_equal(stats_lmm_varcorr(fit, 0, &vr), 0);
    assert_true(vr.sdcor < 1.0);
    stats_lmm_free(fit);
    cohort_free(&c);
}

/* ---- a dense second implementation ----------------------------------------------------- */

/* The profiled criterion from V / sigma^2 = W = I + sum_r Z_r Sigma_r Z_r' / sigma^2 built as
 * a dense n x n matrix (Sigma_r / sigma^2 = T T', T filled by column from theta), Cholesky,
 * GLS: the textbook definitions, with none of lmm.c's blockwise algebra.  Writes the GLS
 * beta, A = X'W^-1X and rss = r'W^-1 r; returns -2 log-likelihood (REML or ML). */
typedef struct dense_out { double crit, logdetW, logdetA, rss; double beta[8], A[64]; } dense_out;

static void dense_eval(const stats_lmm_fit *fit, const double *theta, int reml, dense_out *o)
{
    size_t n = stats_lmm_n(fit), p = stats_lmm_p(fit);
    assert_true(p <= 8);
    double *W = calloc(n * n, sizeof *W);
    for (size_t i = 0; i < n; i++) W[i * n + i] = 1;
    size_t off = 0;
    for (size_t r = 0; r < stats_lmm_nre(fit); r++) {
        size_t k = stats_lmm_re_k(fit, r);
        double T[64] = {0};
        for (size_t c = 0; c < k; c++)
            for (size_t row = c; row < k; row++) T[row * k + c] = theta[off++];
        const double *Z = stats_lmm_re_Z(fit, r);
        const size_t *g = stats_lmm_re_index(fit, r);
        double *B = calloc(n * k, sizeof *B); /* rows z_i' T */
        for (size_t i = 0; i < n; i++)
            for (size_t c = 0; c < k; c++)
                for (size_t a = 0; a < k; a++) B[i * k + c] += Z[i * k + a] * T[a * k + c];
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < n; j++) {
                if (g[i] != g[j]) continue;
                double s = 0;
                for (size_t c = 0; c < k; c++) s += B[i * k + c] * B[j * k + c];
                W[i * n + j] += s;
            }
        free(B);
    }
    /* Cholesky W = L L' in place (lower). */
    double logdetW = 0;
    for (size_t j = 0; j < n; j++) {
        double s = W[j * n + j];
        for (size_t k = 0; k < j; k++) s -= W[j * n + k] * W[j * n + k];
        assert_true(s > 0);
        double l = sqrt(s);
        W[j * n + j] = l;
        logdetW += 2 * log(l);
        for (size_t i = j + 1; i < n; i++) {
            double t = W[i * n + j];
            for (size_t k = 0; k < j; k++) t -= W[i * n + k] * W[j * n + k];
            W[i * n + j] = t / l;
        }
    }
    /* U = L^-1 [X y] */
    double *U = calloc(n * (p + 1), sizeof *U);
    const double *X = stats_lmm_X(fit), *y = stats_lmm_y(fit);
    for (size_t i = 0; i < n; i++) {
        for (size_t c = 0; c <= p; c++) {
            double s = c < p ? X[i * p + c] : y[i];
            for (size_t k = 0; k < i; k++) s -= W[i * n + k] * U[k * (p + 1) + c];
            U[i * (p + 1) + c] = s / W[i * n + i];
        }
    }
    double G[81] = {0};
    for (size_t i = 0; i < n; i++)
        for (size_t a = 0; a <= p; a++)
            for (size_t c = 0; c <= p; c++) G[a * (p + 1) + c] += U[i * (p + 1) + a] * U[i * (p + 1) + c];
    for (size_t a = 0; a < p; a++)
        for (size_t c = 0; c < p; c++) o->A[a * p + c] = G[a * (p + 1) + c];
    /* Gauss-Jordan with partial pivoting on [A | b] for beta and log det A. */
    double M[8 * 9];
    for (size_t a = 0; a < p; a++) {
        for (size_t c = 0; c < p; c++) M[a * (p + 1) + c] = G[a * (p + 1) + c];
        M[a * (p + 1) + p] = G[a * (p + 1) + p];
    }
    double logdetA = 0;
    for (size_t c = 0; c < p; c++) {
        size_t piv = c;
        for (size_t r = c + 1; r < p; r++)
            if (fabs(M[r * (p + 1) + c]) > fabs(M[piv * (p + 1) + c])) piv = r;
        for (size_t l = 0; l <= p; l++) {
            double t = M[c * (p + 1) + l];
            M[c * (p + 1) + l] = M[piv * (p + 1) + l];
            M[piv * (p + 1) + l] = t;
        }
        double pv = M[c * (p + 1) + c];
        logdetA += log(fabs(pv));
        for (size_t r = 0; r < p; r++) {
            if (r == c) continue;
            double fct = M[r * (p + 1) + c] / pv;
            for (size_t l = c; l <= p; l++) M[r * (p + 1) + l] -= fct * M[c * (p + 1) + l];
        }
    }
    double rss = G[p * (p + 1) + p];
    for (size_t a = 0; a < p; a++) {
        o->beta[a] = M[a * (p + 1) + p] / M[a * (p + 1) + a];
        rss -= o->beta[a] * G[a * (p + 1) + p];
    }
    double dn = (double)n, dp = (double)p;
    o->logdetW = logdetW;
    o->logdetA = logdetA;
    o->rss = rss;
    o->crit = reml ? logdetW + logdetA + (dn - dp) * (1 + log(2 * M_PI * rss / (dn - dp)))
                   : logdetW + dn * (1 + log(2 * M_PI * rss / dn));
    free(W);
    free(U);
}

/* p x p inverse by Gauss-Jordan (A symmetric positive definite, small). */
static void small_inverse(const double *A, size_t p, double *Ai)
{
    double M[8 * 16];
    for (size_t a = 0; a < p; a++)
        for (size_t c = 0; c < 2 * p; c++)
            M[a * 2 * p + c] = c < p ? A[a * p + c] : (c - p == a ? 1.0 : 0.0);
    for (size_t c = 0; c < p; c++) {
        double pv = M[c * 2 * p + c];
        for (size_t l = 0; l < 2 * p; l++) M[c * 2 * p + l] /= pv;
        for (size_t r = 0; r < p; r++) {
            if (r == c) continue;
            double fct = M[r * 2 * p + c];
            for (size_t l = 0; l < 2 * p; l++) M[r * 2 * p + l] -= fct * M[c * 2 * p + l];
        }
    }
    for (size_t a = 0; a < p; a++)
        for (size_t c = 0; c < p; c++) Ai[a * p + c] = M[a * 2 * p + p + c];
}

/* 24 subjects x 9 observations; sessions crossed with subjects; units nested in subjects. */
typedef struct small_data {
    double y[216], x[216], z[216];
    const char *subj[216], *sess[216], *unit[216];
    char names[24][16];
    stats_design_column cols[6];
} small_data;

static void small_make(small_data *s, uint64_t seed, double sd_sess)
{
    static const char *sl[3] = {"s1", "s2", "s3"}, *ul[3] = {"u1", "u2", "u3"};
    rng r = {seed, 0, 0};
    double se[3];
    for (int k = 0; k < 3; k++) se[k] = sd_sess * rng_norm(&r);
    size_t i = 0;
    for (int g = 0; g < 24; g++) {
        snprintf(s->names[g], sizeof s->names[g], "S%02d", g);
        double a = 3 * rng_norm(&r), b = 0.6 * rng_norm(&r), c = 0.4 * rng_norm(&r);
        double un[3] = {1.5 * rng_norm(&r), 1.5 * rng_norm(&r), 1.5 * rng_norm(&r)};
        for (int j = 0; j < 9; j++, i++) {
            s->subj[i] = s->names[g];
            s->sess[i] = sl[j % 3];
            s->unit[i] = ul[j / 3];
            s->x[i] = (double)j - 4 + 0.5 * rng_norm(&r);
            s->z[i] = rng_norm(&r);
            s->y[i] = 10 + a + un[j / 3] + se[j % 3] + (1.2 + b) * s->x[i] + (0.7 + c) * s->z[i] +
                      2 * rng_norm(&r);
        }
    }
    s->cols[0] = (stats_design_column){"y", STATS_DESIGN_NUMERIC, s->y, NULL, NULL, 0};
    s->cols[1] = (stats_design_column){"x", STATS_DESIGN_NUMERIC, s->x, NULL, NULL, 0};
    s->cols[2] = (stats_design_column){"z", STATS_DESIGN_NUMERIC, s->z, NULL, NULL, 0};
    s->cols[3] = (stats_design_column){"subj", STATS_DESIGN_TEXT, NULL, s->subj, NULL, 0};
    s->cols[4] = (stats_design_column){"sess", STATS_DESIGN_TEXT, NULL, s->sess, NULL, 0};
    s->cols[5] = (stats_design_column){"unit", STATS_DESIGN_TEXT, NULL, s->unit, NULL, 0};
}

/* Each structure the blockwise factorization distinguishes, checked against the dense
 * implementation: criterion, beta, vcov, the unprofiled devfun, and that the fitted theta
 * is a (bound-constrained) local minimum of the dense criterion. */
static void test_dense_reference(void **state)
{
    (void)state;
    static const char *models[] = {
        "y ~ x + (x | subj)",
        "y ~ x + z + (1 + x + z | subj)",
        "y ~ x + (1 | subj) + (0 + x | subj)",
        "y ~ x + (1 | subj) + (1 | sess)",
        "y ~ x + (x | subj) + (1 | sess)",
        "y ~ x + (1 | subj/unit)",
        "y ~ x + z + (1 | subj) + (1 | sess) + (1 | sess:unit)",
    };
    for (int variant = 0; variant < 2; variant++) {
        small_data s;
        small_make(&s, variant ? 99 : 2024, variant ? 0.0 : 1.2);
        stats_design_frame fr = {216, 6, s.cols};
        for (size_t mi = 0; mi < sizeof models / sizeof models[0]; mi++) {
            for (int reml = 0; reml <= 1; reml++) {
                stats_lmm_options o;
                stats_lmm_options_default(&o);
                o.reml = reml;
                stats_lmm_fit *fit;
                stats_lmm_error err;
                int rc = stats_lmm_fit_formula(models[mi], &fr, &o, &fit, &err);
                if (rc) fprintf(stderr, "%s: %s\n", models[mi], err.msg);
                assert_int_equal(rc, 0);
                const char *id = models[mi];
                size_t nt = stats_lmm_ntheta(fit), p = stats_lmm_p(fit);
                double th[16], crit = stats_lmm_criterion(fit);
                memcpy(th, stats_lmm_theta(fit), nt * sizeof *th);
                dense_out d;
                dense_eval(fit, th, reml, &d);
                check_abs(id, "criterion vs dense", crit, d.crit, 1e-9 * fabs(crit));
                double Ai[64];
                small_inverse(d.A, p, Ai);
                double s2 = d.rss / (double)(reml ? 216 - p : 216);
                check_rel(id, "sigma^2 vs dense", stats_lmm_sigma2(fit), s2, 1e-9);
                for (size_t a = 0; a < p; a++) {
                    check_rel(id, "beta vs dense", stats_lmm_beta(fit)[a], d.beta[a], 1e-9);
                    for (size_t c = 0; c < p; c++)
                        check_rel(id, "vcov vs dense", stats_lmm_vcov(fit)[a * p + c], s2 * Ai[a * p + c], 1e-8);
                }
                /* local minimum of the independent criterion */
                for (size_t i = 0; i < nt; i++) {
                    for (int sg = -1; sg <= 1; sg += 2) {
                        double t2[16];
                        memcpy(t2, th, nt * sizeof *t2);
                        t2[i] += sg * 1e-3 * fmax(fabs(th[i]), 0.05);
                        if (t2[i] < stats_lmm_theta_lower(fit, i)) continue;
                        dense_out e;
                        dense_eval(fit, t2, reml, &e);
                        if (e.crit < crit - 1e-10 * fabs(crit)) {
                            fprintf(stderr, "FAIL %s %s: theta[%zu] %+d step lowers the dense criterion by %.3g\n",
                                    id, reml ? "REML" : "ML", i, sg, crit - e.crit);
                            g_failures++;
                        }
                    }
                }
                /* unprofiled deviance at a point off the optimum */
                double vp[17];
                for (size_t i = 0; i < nt; i++) vp[i] = th[i] * 1.01 + 0.002;
                vp[nt] = stats_lmm_sigma(fit) * 0.97;
                dense_eval(fit, vp, reml, &d);
                double sg2 = vp[nt] * vp[nt], l2 = log(2 * M_PI * sg2);
                double want = d.logdetW + d.rss / sg2 + 216.0 * l2;
                if (reml) want += d.logdetA - (double)p * l2;
                double dev;
                assert_int_equal(stats_lmm_devfun_varpar(fit, vp, &dev), 0);
                check_abs(id, "devfun_varpar vs dense", dev, want, 1e-9 * fabs(want));
                double V[64];
                assert_int_equal(stats_lmm_vcov_varpar(fit, vp, V), 0);
                small_inverse(d.A, p, Ai);
                for (size_t a = 0; a < p * p; a++)
                    check_rel(id, "vcov_varpar vs dense", V[a], sg2 * Ai[a], 1e-8);
                /* Sigma of each term is sigma^2 T T' */
                size_t off = 0;
                for (size_t r = 0; r < stats_lmm_nre(fit); r++) {
                    size_t k = stats_lmm_re_k(fit, r);
                    double T[64] = {0};
                    for (size_t c = 0; c < k; c++)
                        for (size_t row = c; row < k; row++) T[row * k + c] = th[off++];
                    for (size_t a = 0; a < k; a++)
                        for (size_t c = 0; c < k; c++) {
                            double v = 0;
                            for (size_t e = 0; e < k; e++) v += T[a * k + e] * T[c * k + e];
                            check_abs(id, "Sigma", stats_lmm_re_sigma(fit, r)[a * k + c],
                                      stats_lmm_sigma2(fit) * v, 1e-10 * (1 + fabs(stats_lmm_sigma2(fit) * v)));
                        }
                }
                assert_true(stats_lmm_convergence_info(fit)->converged);
                stats_lmm_free(fit);
            }
        }
    }
    assert_int_equal(g_failures, 0);
}

/* ---- errors ---------------------------------------------------------------------------- */

static void test_errors(void **state)
{
    (void)state;
    double y[8] = {3.1, 2.4, 5.9, 4.2, 6.6, 3.3, 2.8, 4.7};
    double yc[8] = {2.5, 2.5, 2.5, 2.5, 2.5, 2.5, 2.5, 2.5};
    double x[8] = {1.5, 2.25, 3.0, 4.5, 5.25, 6.0, 7.5, 8.25};
    const char *g[8] = {"a", "a", "b", "b", "c", "c", "d", "d"};
    const char *g1[8] = {"a", "a", "a", "a", "a", "a", "a", "a"};
    const char *yt[8] = {"hi", "lo", "hi", "lo", "hi", "lo", "hi", "lo"};
    double xnan[8] = {1, 2, NAN, 4, 5, 6, 7, 8};
    stats_design_column cols[] = {
        {"y", STATS_DESIGN_NUMERIC, y, NULL, NULL, 0},      {"yc", STATS_DESIGN_NUMERIC, yc, NULL, NULL, 0},
        {"x", STATS_DESIGN_NUMERIC, x, NULL, NULL, 0},      {"x2", STATS_DESIGN_NUMERIC, x, NULL, NULL, 0},
        {"g", STATS_DESIGN_TEXT, NULL, g, NULL, 0},         {"g1", STATS_DESIGN_TEXT, NULL, g1, NULL, 0},
        {"yt", STATS_DESIGN_TEXT, NULL, yt, NULL, 0},       {"xnan", STATS_DESIGN_NUMERIC, xnan, NULL, NULL, 0},
    };
    stats_design_frame fr = {8, 8, cols};
    stats_design_frame empty = {0, 8, cols};
    stats_lmm_fit *fit = (stats_lmm_fit *)&fr;
    stats_lmm_error err;
    struct { const char *f; const stats_design_frame *fr; int rc; const char *msg; size_t pos; } cases[] = {
        {"y ~ x + (1 | g)", &empty, STATS_LMM_E_EMPTY, "no data", 0},
        {"yc ~ x + (1 | g)", &fr, STATS_LMM_E_CONSTANT_OUTCOME, "constant", 0},
        {"y ~ x + x2 + (1 | g)", &fr, STATS_LMM_E_RANK, "'x2' is a linear combination of 'x'", 0},
        {"y ~ x + (1 | g1)", &fr, STATS_LMM_E_ONE_LEVEL, "single level", 0},
        {"y ~ x + (1 | g", &fr, STATS_LMM_E_PARSE, "expected ')'", 15},
        {"y ~ x + * (1 | g)", &fr, STATS_LMM_E_PARSE, "expected a term", 9},
        {"y x + (1 | g)", &fr, STATS_LMM_E_PARSE, "expected '~'", 3},
        {"yt ~ x + (1 | g)", &fr, STATS_LMM_E_OUTCOME_TEXT, "'yt'", 0},
        {"y ~ x + (1 | nosuch)", &fr, STATS_LMM_E_NO_COLUMN, "nosuch", 0},
        {"y ~ x", &fr, STATS_LMM_E_NO_RANEF, "random-effects", 0},
        {"y ~ (x + g)^2 + (1 | g)", &fr, STATS_LMM_E_UNSUPPORTED, "'^'", 0},
        {"y ~ xnan + (1 | g)", &fr, STATS_LMM_E_DATA, "not finite", 0},
        {"y ~ x + (x | g)", &fr, STATS_LMM_E_DATA, "coefficients for 8 rows", 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fit = (stats_lmm_fit *)&fr;
        int rc = stats_lmm_fit_formula(cases[i].f, cases[i].fr, NULL, &fit, &err);
        if (rc != cases[i].rc || !strstr(err.msg, cases[i].msg))
            fprintf(stderr, "case '%s': rc %d (%s) msg '%s'\n", cases[i].f, rc, stats_lmm_strerror(rc), err.msg);
        assert_int_equal(rc, cases[i].rc);
        assert_null(fit);
        assert_non_null(strstr(err.msg, cases[i].msg));
        if (cases[i].pos) assert_int_equal(err.pos, cases[i].pos);
    }
    assert_int_equal(stats_lmm_fit_formula(NULL, &fr, NULL, &fit, &err), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmm_fit_formula("y ~ x + (1 | g)", &fr, NULL, NULL, &err), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmm_fit_design(NULL, NULL, &fit, &err), STATS_LMM_E_ARG);

    /* A design without random effects given straight to stats_lmm_fit_design. */
    stats_formula *fo;
    assert_int_equal(stats_formula_parse("y ~ x", &fo, NULL), 0);
    stats_design *d;
    assert_int_equal(stats_design_build(fo, &fr, &d, NULL), 0);
    assert_int_equal(stats_lmm_fit_design(d, NULL, &fit, &err), STATS_LMM_E_NO_RANEF);
    assert_null(fit);
    stats_design_free(d);
    stats_formula_free(fo);

    /* A good fit, then bad arguments to the evaluation interface. */
    assert_int_equal(stats_lmm_fit_formula("y ~ x + (1 | g)", &fr, NULL, &fit, &err), 0);
    double vp[2] = {0.5, 0.0}, dev, V[4];
    assert_int_equal(stats_lmm_devfun_varpar(fit, vp, &dev), STATS_LMM_E_ARG);
    vp[1] = -1;
    assert_int_equal(stats_lmm_vcov_varpar(fit, vp, V), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmm_devfun_varpar(NULL, vp, &dev), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmm_varpar(fit, NULL), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmm_devcomp_at(fit, NULL, NULL), STATS_LMM_E_ARG);
    stats_lmm_varcorr_row vr;
    assert_int_equal(stats_lmm_varcorr(fit, stats_lmm_nvarcorr(fit), &vr), STATS_LMM_E_ARG);
    double cv;
    assert_int_equal(stats_lmm_ranef(fit, 0, 99, 0, &cv, NULL), STATS_LMM_E_ARG);
    assert_int_equal(stats_lmm_ranef(fit, 1, 0, 0, &cv, NULL), STATS_LMM_E_ARG);
    assert_null(stats_lmm_theta_name(fit, 5));
    assert_true(isnan(stats_lmm_se(fit, 9)));
    stats_lmm_free(fit);
    stats_lmm_free(NULL);

    /* The iteration limit: no convergence, but the last iterate is handed back. */
    stats_lmm_options o;
    stats_lmm_options_default(&o);
    o.max_iter = 1;
    o.gtol = 0;
    o.xtol = 0;
    int rc = stats_lmm_fit_formula("y ~ x + (1 | g)", &fr, &o, &fit, &err);
    assert_int_equal(rc, STATS_LMM_E_NO_CONVERGENCE);
    assert_non_null(fit);
    assert_false(stats_lmm_convergence_info(fit)->converged);
    assert_non_null(strstr(err.msg, "iteration limit"));
    stats_lmm_free(fit);
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < STATS_LMM_STATUS_COUNT; s++) {
        assert_non_null(stats_lmm_strerror(s));
        assert_null(strstr(stats_lmm_strerror(s), "unknown"));
    }
    assert_non_null(strstr(stats_lmm_strerror(STATS_LMM_STATUS_COUNT), "unknown"));
    assert_non_null(strstr(stats_lmm_strerror(-1), "unknown"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sleepstudy),     cmocka_unit_test(test_dyestuff),
        cmocka_unit_test(test_dyestuff2),      cmocka_unit_test(test_penicillin),
        cmocka_unit_test(test_pastes),         cmocka_unit_test(test_cake),
        cmocka_unit_test(test_orthodont),      cmocka_unit_test(test_ergostool),
        cmocka_unit_test(test_sim_cohort),     cmocka_unit_test(test_boundary_exact),
        cmocka_unit_test(test_generated_cohort),
        cmocka_unit_test(test_dense_reference),
        cmocka_unit_test(test_errors),         cmocka_unit_test(test_strerror),
    };
    const struct CMUnitTest big[] = {cmocka_unit_test(test_big_cohort)};
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    const char *want_big = getenv("PITCHLAB_BIG");
    if (want_big && strcmp(want_big, "1") == 0) failed += cmocka_run_group_tests(big, NULL, NULL);
    return failed;
}
