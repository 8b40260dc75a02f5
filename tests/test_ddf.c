/* test_ddf.c - Satterthwaite, Kenward-Roger, containment df and Type III tests (ddf.c)
 * against lmerTest / pbkrtest in ../shared/data/stats (every .ref.json record), closed-form containment
 * cases, closed-form distribution tails, and every error path that can be provoked.
 *
 * The fit enters through ddf_refmodel.h: X and Z from the CSVs, theta and sigma from the
 * records, devfun_vp and vcov(beta) from a dense implementation written for the test.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_linalg.h>

#include "ddf_refmodel.h"
#include "stats/ddf.h"

typedef struct rec_id {
    const char *stem, *id;
} rec_id;

static rec_id records[] = {
    {"cake", "cake_add_REML"},          {"cake", "cake_add_ML"},
    {"cake", "cake_int_REML"},          {"cake", "cake_int_ML"},
    {"dyestuff", "dye_REML"},           {"dyestuff", "dye_ML"},
    {"dyestuff2", "dye2_REML"},         {"dyestuff2", "dye2_ML"},
    {"ergostool", "ergo_REML"},         {"ergostool", "ergo_ML"},
    {"orthodont", "orth_int_REML"},     {"orthodont", "orth_int_ML"},
    {"orthodont", "orth_slope_REML"},   {"orthodont", "orth_slope_ML"},
    {"pastes", "pastes_REML"},          {"pastes", "pastes_ML"},
    {"penicillin", "pen_REML"},         {"penicillin", "pen_ML"},
    {"sim_cohort_6335", "sim_main_REML"}, {"sim_cohort_6335", "sim_main_ML"},
    {"sim_cohort_6335", "sim_lean_REML"}, {"sleepstudy", "sleep_int_REML"},
    {"sleepstudy", "sleep_int_ML"},     {"sleepstudy", "sleep_slope_REML"},
    {"sleepstudy", "sleep_slope_ML"},   {"sleepstudy", "sleep_uncorr_REML"},
    {"sleepstudy", "sleep_uncorr_ML"},
};

#define CHECK_REL(a, b, tol, what)                                                                    \
    do {                                                                                              \
        double a_ = (a), b_ = (b);                                                                    \
        if (!(rm_rel(a_, b_) <= (tol))) {                                                             \
            print_error("%s: %s = %.17g, reference %.17g (rel %.3g > %.3g)\n", id, (what), a_, b_,     \
                        rm_rel(a_, b_), (double)(tol));                                               \
            fail();                                                                                   \
        }                                                                                             \
    } while (0)

#define CHECK_ABS(a, b, tol, what)                                                                    \
    do {                                                                                              \
        double a_ = (a), b_ = (b);                                                                    \
        if (!(fabs(a_ - b_) <= (tol))) {                                                              \
            print_error("%s: %s = %.17g, reference %.17g (abs %.3g > %.3g)\n", id, (what), a_, b_,     \
                        fabs(a_ - b_), (double)(tol));                                                \
            fail();                                                                                   \
        }                                                                                             \
    } while (0)

/* Coefficient indices of an anova term ("recipe:temp"): those whose variables match. */
static size_t term_coefs(const refmodel *m, const char *term, size_t *coef)
{
    size_t nc = 0;
    for (size_t j = 0; j < m->p; j++) {
        char vars[256];
        assert_int_equal(rm_coef_vars(m, m->coef_names[j], vars, sizeof vars), 0);
        if (strcmp(vars, term) == 0)
            coef[nc++] = j;
    }
    return nc;
}

/* rdX of lmerTest (every level of every factor of every term) for the record's terms,
 * and the type 3 contrasts from it; terms are the anova rows' terms in order. */
typedef struct t3set {
    size_t nterms;
    stats_ddf_term terms[8];
    size_t coef[8][RM_MAXCOLS];
    char vars[8][4][64];
    const char *varp[8][4];
    unsigned char numeric[8][4];
    double L[RM_MAXCOLS * RM_MAXCOLS];
    size_t nrows[8];
} t3set;

static void build_type3(const refmodel *m, const cJSON *rows, t3set *ts)
{
    memset(ts, 0, sizeof *ts);
    const cJSON *row;
    size_t prd = 1;
    cJSON_ArrayForEach(row, rows)
    {
        size_t t = ts->nterms++;
        assert_true(t < 8);
        const char *term = rm_get(row, "term")->valuestring;
        size_t nc = term_coefs(m, term, ts->coef[t]);
        assert_true(nc > 0);
        char tmp[256];
        snprintf(tmp, sizeof tmp, "%s", term);
        char *save = NULL;
        size_t nv = 0, combos = 1;
        for (char *v = strtok_r(tmp, ":", &save); v; v = strtok_r(NULL, ":", &save)) {
            snprintf(ts->vars[t][nv], 64, "%s", v);
            ts->varp[t][nv] = ts->vars[t][nv];
            ts->numeric[t][nv] = !rm_is_factor(m, v);
            if (!ts->numeric[t][nv])
                combos *= (size_t)cJSON_GetArraySize(rm_get(rm_get(rm_get(m->root, "columns"), v), "levels"));
            nv++;
        }
        prd += combos;
        ts->terms[t] = (stats_ddf_term){term, nc, ts->coef[t], nv, ts->varp[t], ts->numeric[t], NULL, 0};
    }
    if (ts->nterms == 0)
        return;
    double *rdx = malloc(m->n * prd * sizeof *rdx);
    long *map = malloc(prd * sizeof *map);
    size_t c = 0;
    map[c] = 0; /* (Intercept) is column 0 of every record with terms */
    assert_string_equal(m->coef_names[0], "(Intercept)");
    for (size_t r = 0; r < m->n; r++)
        rdx[r * prd] = 1.0;
    c++;
    for (size_t t = 0; t < ts->nterms; t++) {
        const stats_ddf_term *tt = &ts->terms[t];
        size_t nlev[4], idx[4] = {0};
        for (size_t v = 0; v < tt->nvars; v++)
            nlev[v] = tt->numeric[v] ? 1
                                     : (size_t)cJSON_GetArraySize(
                                           rm_get(rm_get(rm_get(m->root, "columns"), tt->vars[v]), "levels"));
        for (;;) {
            char name[256] = "";
            for (size_t v = 0; v < tt->nvars; v++) {
                if (v)
                    strcat(name, ":");
                strcat(name, tt->vars[v]);
                if (!tt->numeric[v]) {
                    const cJSON *lv = rm_get(rm_get(rm_get(m->root, "columns"), tt->vars[v]), "levels");
                    strcat(name, cJSON_GetArrayItem(lv, (int)idx[v])->valuestring);
                }
            }
            map[c] = -1;
            for (size_t j = 0; j < m->p; j++)
                if (strcmp(m->coef_names[j], name) == 0)
                    map[c] = (long)j;
            for (size_t r = 0; r < m->n; r++) {
                double val = 1.0;
                char tmp2[256];
                snprintf(tmp2, sizeof tmp2, "%s", name);
                char *save = NULL;
                for (char *part = strtok_r(tmp2, ":", &save); part; part = strtok_r(NULL, ":", &save)) {
                    double pv;
                    char var[64];
                    assert_int_equal(rm_part_value(m, part, r, &pv, var, sizeof var), 0);
                    val *= pv;
                }
                rdx[r * prd + c] = val;
            }
            c++;
            size_t v = 0; /* next level combination, first variable fastest */
            while (v < tt->nvars && ++idx[v] == nlev[v])
                idx[v++] = 0;
            if (v == tt->nvars)
                break;
        }
    }
    assert_true(c == prd);
    assert_int_equal(stats_ddf_type3_contrasts(m->n, m->p, m->x, prd, rdx, map, ts->nterms, ts->terms, ts->L, ts->nrows),
                     STATS_DDF_OK);
    size_t row0 = 0;
    for (size_t t = 0; t < ts->nterms; t++) {
        ts->terms[t].L = ts->L + row0 * m->p;
        ts->terms[t].nrows = ts->nrows[t];
        row0 += ts->terms[t].ncoef;
    }
    free(rdx);
    free(map);
}

static void check_anova(const refmodel *m, const cJSON *rows, int kr, const stats_ddf_satt *s, const stats_ddf_kr *k,
                        double dftol, const char *id)
{
    static t3set ts;
    build_type3(m, rows, &ts);
    const cJSON *row;
    size_t t = 0;
    cJSON_ArrayForEach(row, rows)
    {
        stats_ddf_ftest f;
        if (kr)
            assert_int_equal(stats_ddf_kr_ftest(k, ts.terms[t].L, ts.terms[t].nrows, &f), STATS_DDF_OK);
        else
            assert_int_equal(stats_ddf_satt_ftest(s, ts.terms[t].L, ts.terms[t].nrows, &f), STATS_DDF_OK);
        t++;
        assert_true(f.num_df == rm_num(row, "num_df"));
        CHECK_REL(f.f_value, rm_num(row, "F_value"), 1e-6, "F");
        CHECK_REL(f.sum_sq, rm_num(row, "sum_sq"), 1e-6, "sum_sq");
        CHECK_REL(f.mean_sq, rm_num(row, "mean_sq"), 1e-6, "mean_sq");
        CHECK_REL(f.den_df, rm_num(row, "den_df"), dftol, "anova den_df");
        CHECK_ABS(f.p_value, rm_num(row, "p_value"), 1e-6, "anova p");
        if (rm_num(row, "p_value") > 1e-300)
            CHECK_REL(f.p_value, rm_num(row, "p_value"), 1e-4, "anova p (relative)");
    }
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
    const cJSON *rec = m.rec;
    /* The dense reference itself: criterion, beta and vcov at lme4's theta. */
    double dev;
    assert_int_equal(rm_devfun(&m, m.varpar, &dev), 0);
    CHECK_ABS(dev, m.reml ? rm_num(rec, "REMLcrit") : rm_num(rec, "deviance_ML"), 1e-6, "criterion");
    const cJSON *fixef = rm_get(rec, "fixef");
    const cJSON *unadj = rm_get(rm_get(rec, "vcov_fixef"), "unadjusted");
    for (size_t j = 0; j < m.p; j++) {
        const cJSON *fe = cJSON_GetArrayItem(fixef, (int)j);
        CHECK_REL(m.beta[j], rm_num(fe, "estimate"), 1e-7, "beta");
        for (size_t c = 0; c < m.p; c++) {
            double ref = cJSON_GetArrayItem(cJSON_GetArrayItem(unadj, (int)j), (int)c)->valuedouble;
            CHECK_ABS(m.vcov[j * m.p + c], ref, 1e-7 * sqrt(m.vcov[j * m.p + j] * m.vcov[c * m.p + c]), "vcov");
        }
    }

    stats_ddf_model dm = rm_model(&m);
    stats_ddf_satt *s = NULL;
    assert_int_equal(stats_ddf_satt_alloc(&dm, &s), STATS_DDF_OK);
    double worst_df = 0.0;
    for (size_t j = 0; j < m.p; j++) {
        const cJSON *fe = cJSON_GetArrayItem(fixef, (int)j);
        double l[RM_MAXCOLS] = {0};
        l[j] = 1.0;
        stats_ddf_ttest t;
        assert_int_equal(stats_ddf_satt_contrast(s, l, &t), STATS_DDF_OK);
        CHECK_REL(t.se, rm_num(fe, "std_error"), 1e-6, "SE");
        CHECK_REL(t.t, rm_num(fe, "t_value"), 1e-6, "t");
        CHECK_REL(t.df, rm_num(fe, "df_satterthwaite"), 1e-5, "Satterthwaite df");
        CHECK_ABS(t.p, rm_num(fe, "p_satterthwaite"), 1e-6, "Satterthwaite p");
        worst_df = fmax(worst_df, rm_rel(t.df, rm_num(fe, "df_satterthwaite")));
        double df2;
        assert_int_equal(stats_ddf_satt_df(s, l, &df2), STATS_DDF_OK);
        assert_true(df2 == t.df);
    }
    check_anova(&m, rm_get(rm_get(rec, "anova_type3_satterthwaite"), "rows"), 0, s, NULL, 1e-5, id);
    size_t nneg, nzero;
    stats_ddf_satt_hessian_notes(s, &nneg, &nzero);
    assert_int_equal(nneg, 0); /* no record carries lmerTest's convergence warning */
    fprintf(stderr, "%-18s Satterthwaite df max rel diff %.2e, Hessian zero eigenvalues %zu\n", id, worst_df,
            nzero);
    stats_ddf_satt_free(s);

    /* The same at the tight refit's optimum (orth_slope_ML's default fit stopped early). */
    const cJSON *tight = rm_get(rec, "tight_refit");
    if (tight && cJSON_IsArray(rm_get(tight, "theta"))) {
        refmodel mt = m; /* shares the data; only varpar and the derived beta/vcov differ */
        for (size_t i = 0; i < m.ntheta; i++)
            mt.varpar[i] = cJSON_GetArrayItem(rm_get(tight, "theta"), (int)i)->valuedouble;
        mt.varpar[m.ntheta] = rm_num(tight, "sigma");
        assert_int_equal(rm_eval(&mt, mt.varpar, NULL, mt.vcov, mt.beta), 0);
        stats_ddf_model dt = rm_model(&mt);
        stats_ddf_satt *st = NULL;
        assert_int_equal(stats_ddf_satt_alloc(&dt, &st), STATS_DDF_OK);
        for (size_t j = 0; j < m.p; j++) {
            const cJSON *fe = cJSON_GetArrayItem(rm_get(tight, "fixef"), (int)j);
            double l[RM_MAXCOLS] = {0};
            l[j] = 1.0;
            stats_ddf_ttest t;
            assert_int_equal(stats_ddf_satt_contrast(st, l, &t), STATS_DDF_OK);
            CHECK_REL(t.df, rm_num(fe, "df_satterthwaite"), 1e-5, "tight_refit Satterthwaite df");
            CHECK_REL(t.se, rm_num(fe, "std_error"), 1e-6, "tight_refit SE");
            CHECK_ABS(t.p, rm_num(fe, "p_satterthwaite"), 1e-6, "tight_refit p");
        }
        stats_ddf_satt_free(st);
    }

    stats_ddf_kr *k = NULL;
    if (!m.reml) {
        assert_int_equal(stats_ddf_kr_alloc(&dm, &k), STATS_DDF_E_NOTREML);
        assert_null(k);
        rm_free(&m);
        return;
    }
    assert_int_equal(stats_ddf_kr_alloc(&dm, &k), STATS_DDF_OK);
    const double *pa = stats_ddf_kr_vcov_adj(k);
    const cJSON *adj = rm_get(rm_get(rec, "vcov_fixef"), "kenward_roger_adjusted");
    double worst_kr = 0.0;
    for (size_t j = 0; j < m.p; j++) {
        for (size_t c = 0; c < m.p; c++) {
            double ref = cJSON_GetArrayItem(cJSON_GetArrayItem(adj, (int)j), (int)c)->valuedouble;
            CHECK_ABS(pa[j * m.p + c], ref, 1e-6 * sqrt(pa[j * m.p + j] * pa[c * m.p + c]), "KR vcov");
        }
        const cJSON *fe = cJSON_GetArrayItem(fixef, (int)j);
        double l[RM_MAXCOLS] = {0};
        l[j] = 1.0;
        stats_ddf_ttest t;
        assert_int_equal(stats_ddf_kr_contrast(k, l, &t), STATS_DDF_OK);
        CHECK_REL(t.se, rm_num(fe, "se_kenward_roger"), 1e-6, "KR SE");
        CHECK_REL(t.df, rm_num(fe, "df_kenward_roger"), 1e-6, "KR df");
        CHECK_REL(t.t, rm_num(fe, "t_kenward_roger"), 1e-6, "KR t");
        CHECK_ABS(t.p, rm_num(fe, "p_kenward_roger"), 1e-6, "KR p");
        worst_kr = fmax(worst_kr, rm_rel(t.df, rm_num(fe, "df_kenward_roger")));
        double df2;
        assert_int_equal(stats_ddf_kr_df(k, l, &df2), STATS_DDF_OK);
        assert_true(df2 == t.df);
    }
    check_anova(&m, rm_get(rm_get(rec, "anova_type3_kenward_roger"), "rows"), 1, NULL, k, 1e-6, id);
    fprintf(stderr, "%-18s Kenward-Roger df max rel diff %.2e\n", id, worst_kr);
    stats_ddf_kr_free(k);
    rm_free(&m);
}

/* ---- containment on balanced designs with closed-form df ---------------------------- */

typedef struct test_design {
    size_t n, p;
    double x[2000];
    size_t lev[3][200];
    double one[200], wz[200];
    stats_ddf_reterm terms[3];
    double sig[3];
} test_design;

/* G groups x m observations; X = [1, b (between), w (within)] as asked. */
static void make_groups(test_design *d, size_t G, size_t mm, int with_b)
{
    memset(d, 0, sizeof *d);
    d->n = G * mm;
    d->p = with_b ? 3 : 2;
    for (size_t g = 0; g < G; g++)
        for (size_t j = 0; j < mm; j++) {
            size_t i = g * mm + j;
            double b = 1.7 * (double)(g % 4) + 0.3 * (double)g, w = 2.385 * (double)j - 0.41 * (double)(g % 3);
            size_t c = 0;
            d->x[i * d->p + c++] = 1.0;
            if (with_b)
                d->x[i * d->p + c++] = b;
            d->x[i * d->p + c] = w;
            d->lev[0][i] = g;
            d->one[i] = 1.0;
            d->wz[i] = w;
        }
    d->sig[0] = 1.0;
    d->terms[0] = (stats_ddf_reterm){1, G, d->lev[0], d->one, &d->sig[0]};
    d->terms[1] = (stats_ddf_reterm){1, G, d->lev[0], d->wz, &d->sig[1]};
}

static stats_ddf_model design_model(test_design *d, size_t nterms)
{
    stats_ddf_model m;
    memset(&m, 0, sizeof m);
    m.n = d->n;
    m.p = d->p;
    m.x = d->x;
    m.nterms = nterms;
    m.terms = d->terms;
    return m;
}

static void test_contain_intercept_within(void **state)
{
    (void)state;
    test_design d;
    const size_t G = 9, mm = 7;
    make_groups(&d, G, mm, 0);
    stats_ddf_model m = design_model(&d, 1);
    static const char *const vw[] = {"w"}, *const vg[] = {"g"};
    size_t c0 = 0, c1 = 1;
    stats_ddf_term fix[2] = {{"(Intercept)", 1, &c0, 0, NULL, NULL, NULL, 0}, {"w", 1, &c1, 1, vw, NULL, NULL, 0}};
    size_t col0 = 0;
    stats_ddf_reffect eff = {0, 1, &col0, 1, vg};
    double df[2];
    assert_int_equal(stats_ddf_contain(&m, 2, fix, 1, &eff, df), STATS_DDF_OK);
    /* Intercept: rank contribution of g = (G + 1) - 2; w: residual N - rank([X Z]). */
    assert_true(df[0] == (double)(G - 1));
    assert_true(df[1] == (double)(G * mm - G - 1));
    /* No random effect: everything gets N - rank(X). */
    assert_int_equal(stats_ddf_contain(&m, 2, fix, 0, NULL, df), STATS_DDF_OK);
    assert_true(df[0] == (double)(G * mm - 2) && df[1] == (double)(G * mm - 2));
}

static void test_contain_between(void **state)
{
    (void)state;
    test_design d;
    const size_t G = 11, mm = 5;
    make_groups(&d, G, mm, 1);
    stats_ddf_model m = design_model(&d, 1);
    static const char *const vb[] = {"b"}, *const vw[] = {"w"}, *const vbg[] = {"b", "g"},
                             *const vg[] = {"g"};
    size_t c0 = 0, c1 = 1, c2 = 2, col0 = 0;
    stats_ddf_term fix[3] = {{"(Intercept)", 1, &c0, 0, NULL, NULL, NULL, 0}, {"b", 1, &c1, 1, vb, NULL, NULL, 0}, {"w", 1, &c2, 1, vw, NULL, NULL, 0}};
    /* (1 | b:g): the grouping names b, so it contains the between-group term. */
    stats_ddf_reffect eff = {0, 1, &col0, 2, vbg};
    double df[3];
    assert_int_equal(stats_ddf_contain(&m, 3, fix, 1, &eff, df), STATS_DDF_OK);
    assert_true(df[0] == (double)(G - 2)); /* groups - rank of X's between part (1, b) */
    assert_true(df[1] == (double)(G - 2));
    assert_true(df[2] == (double)(G * mm - G - 1));
    /* (1 | g): syntactically b is not contained, so it gets the residual df as in SAS. */
    stats_ddf_reffect eff2 = {0, 1, &col0, 1, vg};
    assert_int_equal(stats_ddf_contain(&m, 3, fix, 1, &eff2, df), STATS_DDF_OK);
    assert_true(df[0] == (double)(G - 2) && df[1] == (double)(G * mm - G - 1) && df[2] == df[1]);
}

static void test_contain_random_slope(void **state)
{
    (void)state;
    test_design d;
    const size_t G = 8, mm = 6;
    make_groups(&d, G, mm, 0);
    /* (1 + w | g) as one two-column term: SAS effects g (column 0) and w*g (column 1). */
    double zz[400];
    for (size_t i = 0; i < d.n; i++) {
        zz[2 * i] = 1.0;
        zz[2 * i + 1] = d.wz[i];
    }
    double sig[4] = {1.0, 0.1, 0.1, 0.5};
    d.terms[0] = (stats_ddf_reterm){2, G, d.lev[0], zz, sig};
    stats_ddf_model m = design_model(&d, 1);
    static const char *const vw[] = {"w"}, *const vg[] = {"g"}, *const vwg[] = {"w", "g"};
    size_t c0 = 0, c1 = 1, col0 = 0, col1 = 1;
    stats_ddf_term fix[2] = {{"(Intercept)", 1, &c0, 0, NULL, NULL, NULL, 0}, {"w", 1, &c1, 1, vw, NULL, NULL, 0}};
    /* given slope first: the fewer-variables-first rule must still take g first */
    stats_ddf_reffect eff[2] = {{0, 1, &col1, 2, vwg}, {0, 1, &col0, 1, vg}};
    double df[2];
    assert_int_equal(stats_ddf_contain(&m, 2, fix, 2, eff, df), STATS_DDF_OK);
    assert_true(df[0] == (double)(G - 1)); /* min(G - 1, G - 1) */
    assert_true(df[1] == (double)(G - 1)); /* w*g adds G - 1 (w itself is in span already) */
}

/* rank of an n x m row-major matrix by GSL's pivoted QR (an implementation independent of
 * ddf.c's Gram-Schmidt), columns scaled to unit norm, tolerance 1e-9 of the largest |R_kk|. */
static size_t qr_rank(size_t n, size_t m, const double *a)
{
    gsl_matrix *A = gsl_matrix_alloc(n, m);
    for (size_t j = 0; j < m; j++) {
        double s = 0.0;
        for (size_t i = 0; i < n; i++)
            s += a[i * m + j] * a[i * m + j];
        s = s > 0.0 ? sqrt(s) : 1.0;
        for (size_t i = 0; i < n; i++)
            gsl_matrix_set(A, i, j, a[i * m + j] / s);
    }
    size_t mn = n < m ? n : m;
    gsl_vector *tau = gsl_vector_alloc(mn), *norm = gsl_vector_alloc(m);
    gsl_permutation *perm = gsl_permutation_alloc(m);
    int sg;
    gsl_linalg_QRPT_decomp(A, tau, perm, &sg, norm);
    size_t r = 0;
    double r0 = fabs(gsl_matrix_get(A, 0, 0));
    while (r < mn && fabs(gsl_matrix_get(A, r, r)) > 1e-9 * r0)
        r++;
    gsl_matrix_free(A);
    gsl_vector_free(tau);
    gsl_vector_free(norm);
    gsl_permutation_free(perm);
    return r;
}

/* Unbalanced groups, a covariate constant in some groups, random intercept and slope:
 * the blockwise ranks against ranks of the dense [X Z] prefixes. */
static void test_contain_unbalanced(void **state)
{
    (void)state;
    enum { G = 13, NMAX = 120 };
    static double x[NMAX * 3], zz[NMAX * 2], xz[NMAX * (3 + 2 * G)];
    static size_t lev[NMAX];
    size_t n = 0;
    for (size_t g = 0; g < G; g++) {
        size_t ng = 2 + (g * 7) % 9;
        for (size_t j = 0; j < ng; j++, n++) {
            double w = (g % 4 == 0) ? 1.5 : 0.37 * (double)j * (double)j - 0.2 * (double)g; /* flat in some groups */
            double b = 0.9 * (double)(g % 5);
            x[n * 3 + 0] = 1.0;
            x[n * 3 + 1] = b;
            x[n * 3 + 2] = w;
            zz[n * 2] = 1.0;
            zz[n * 2 + 1] = w;
            lev[n] = g;
        }
    }
    double sig[4] = {1.0, 0.0, 0.0, 1.0};
    stats_ddf_reterm term = {2, G, lev, zz, sig};
    stats_ddf_model m;
    memset(&m, 0, sizeof m);
    m.n = n;
    m.p = 3;
    m.x = x;
    m.nterms = 1;
    m.terms = &term;
    static const char *const vb[] = {"b"}, *const vw[] = {"w"}, *const vg[] = {"g"}, *const vwg[] = {"w", "g"};
    size_t c0 = 0, c1 = 1, c2 = 2, col0 = 0, col1 = 1;
    stats_ddf_term fix[3] = {{"(Intercept)", 1, &c0, 0, NULL, NULL, NULL, 0},
                       {"b", 1, &c1, 1, vb, NULL, NULL, 0},
                       {"w", 1, &c2, 1, vw, NULL, NULL, 0}};
    stats_ddf_reffect eff[2] = {{0, 1, &col0, 1, vg}, {0, 1, &col1, 2, vwg}};
    double df[3];
    assert_int_equal(stats_ddf_contain(&m, 3, fix, 2, eff, df), STATS_DDF_OK);
    /* dense prefixes: [X], [X Z_g], [X Z_g Z_wg] */
    size_t mcol[3] = {3, 3 + G, 3 + 2 * G}, rk[3];
    for (size_t s = 0; s < 3; s++) {
        for (size_t i = 0; i < n; i++) {
            for (size_t j = 0; j < 3; j++)
                xz[i * mcol[s] + j] = x[i * 3 + j];
            for (size_t g = 0; g < G && s >= 1; g++)
                xz[i * mcol[s] + 3 + g] = lev[i] == g ? 1.0 : 0.0;
            for (size_t g = 0; g < G && s >= 2; g++)
                xz[i * mcol[s] + 3 + G + g] = lev[i] == g ? zz[i * 2 + 1] : 0.0;
        }
        rk[s] = qr_rank(n, mcol[s], xz);
    }
    /* intercept: contained in both effects, the smaller contribution (w*g's here) */
    assert_true(df[0] == (double)(rk[2] - rk[1]) && rk[2] - rk[1] < rk[1] - rk[0]);
    assert_true(df[1] == (double)(n - rk[2]));           /* b: not contained */
    assert_true(df[2] == (double)(rk[2] - rk[1]));       /* w: contained in w*g */
    assert_true(rk[2] - rk[1] < rk[1] - rk[0]);          /* the flat groups add nothing for w*g */
}

/* The balanced split plot (Oats-like): blocks B, varieties V as whole plots, nitrogen N
 * as split plots; classical ANOVA df: B 5, whole-plot error 10, split-plot error 45. */
static void test_contain_split_plot(void **state)
{
    (void)state;
    enum { NB = 6, NV = 3, NN = 4, N = NB * NV * NN, P = 12 };
    static double x[N * P], one[N];
    static size_t lb[N], lbv[N];
    size_t i = 0;
    for (size_t b = 0; b < NB; b++)
        for (size_t v = 0; v < NV; v++)
            for (size_t nn = 0; nn < NN; nn++, i++) {
                double *r = x + i * P;
                memset(r, 0, P * sizeof *r);
                r[0] = 1.0;
                if (v > 0)
                    r[v] = 1.0; /* V2, V3 */
                if (nn > 0)
                    r[2 + nn] = 1.0; /* N2..N4 */
                if (v > 0 && nn > 0)
                    r[6 + (v - 1) * 3 + (nn - 1)] = 1.0; /* V:N */
                one[i] = 1.0;
                lb[i] = b;
                lbv[i] = b * NV + v;
            }
    double s1 = 2.0, s2 = 3.0;
    stats_ddf_reterm terms[2] = {{1, NB * NV, lbv, one, &s2}, {1, NB, lb, one, &s1}};
    stats_ddf_model m;
    memset(&m, 0, sizeof m);
    m.n = N;
    m.p = P;
    m.x = x;
    m.nterms = 2;
    m.terms = terms;
    static const char *const vV[] = {"V"}, *const vN[] = {"N"}, *const vVN[] = {"V", "N"},
                             *const vB[] = {"B"}, *const vBV[] = {"B", "V"};
    size_t ci[1] = {0}, cv[2] = {1, 2}, cn[3] = {3, 4, 5}, cvn[6] = {6, 7, 8, 9, 10, 11}, col0 = 0;
    stats_ddf_term fix[4] = {{"(Intercept)", 1, ci, 0, NULL, NULL, NULL, 0}, {"V", 2, cv, 1, vV, NULL, NULL, 0}, {"N", 3, cn, 1, vN, NULL, NULL, 0},
                       {"V:N", 6, cvn, 2, vVN, NULL, NULL, 0}};
    /* lme4 orders the B:V term first; the rule orders by variable count itself. */
    stats_ddf_reffect eff[2] = {{0, 1, &col0, 2, vBV}, {1, 1, &col0, 1, vB}};
    double df[4];
    assert_int_equal(stats_ddf_contain(&m, 4, fix, 2, eff, df), STATS_DDF_OK);
    assert_true(df[0] == 5.0 && df[1] == 10.0 && df[2] == 45.0 && df[3] == 45.0);

    /* Type III with containment: F for a single coefficient is beta^2 / C_jj. */
    double beta[P], vcov[P * P];
    for (size_t a = 0; a < P; a++) {
        beta[a] = 0.37 * (double)a - 1.1;
        for (size_t c = 0; c < P; c++)
            vcov[a * P + c] = (a == c ? 0.9 + 0.05 * (double)a : 0.0) + 0.02;
    }
    m.beta = beta;
    m.vcov = vcov;
    m.sigma2 = 2.385;
    stats_ddf_term one_t = {"V:N one", 1, &cvn[2], 2, vVN, NULL, NULL, 0};
    stats_ddf_ftest row;
    double one_df, one_L[P] = {0};
    one_L[8] = 1.0;
    assert_int_equal(stats_ddf_contain(&m, 1, &one_t, 2, eff, &one_df), STATS_DDF_OK);
    assert_int_equal(stats_ddf_wald_ftest(P, beta, vcov, one_L, 1, one_df, m.sigma2, &row), STATS_DDF_OK);
    double f = beta[8] * beta[8] / vcov[8 * P + 8];
    assert_true(rm_rel(row.f_value, f) < 1e-14);
    assert_true(row.den_df == 45.0 && row.num_df == 1.0);
    assert_true(fabs(row.p_value - gsl_cdf_fdist_Q(f, 1.0, 45.0)) < 1e-12);
    assert_true(rm_rel(row.sum_sq, f * 2.385) < 1e-14);
    /* and the matching Wald t */
    double l[P] = {0};
    l[8] = 1.0;
    stats_ddf_ttest t;
    assert_int_equal(stats_ddf_wald_contrast(P, beta, vcov, l, 45.0, &t), STATS_DDF_OK);
    assert_true(rm_rel(t.t * t.t, f) < 1e-14);
    assert_true(fabs(t.p - row.p_value) < 1e-14);
}

/* ---- distribution tails ------------------------------------------------------------- */

static void test_tails(void **state)
{
    (void)state;
    /* Closed forms: df = 1 (Cauchy) and df = 2. */
    const double ts[] = {0.013, 0.7, 2.385, 17.0, 4.2e3, 9.1e7};
    for (size_t i = 0; i < sizeof ts / sizeof ts[0]; i++) {
        double t = ts[i];
        double c1 = 2.0 / M_PI * atan(1.0 / t);
        double c2 = 1.0 - t / sqrt(2.0 + t * t);
        if (t > 10.0) /* avoid the cancellation in the closed form itself */
            c2 = 2.0 / (sqrt(2.0 + t * t) * (sqrt(2.0 + t * t) + t));
        assert_true(rm_rel(stats_ddf_pvalue_t(t, 1.0), c1) < 1e-12);
        assert_true(rm_rel(stats_ddf_pvalue_t(-t, 2.0), c2) < 1e-12);
        assert_true(rm_rel(stats_ddf_pvalue_t(t, INFINITY), erfc(t / M_SQRT2)) < 1e-15 || t > 30.0);
    }
    /* Against GSL's cdf where that is accurate (moderate arguments). */
    const double dfs[] = {3.5, 24.0, 161.00000005, 6149.25};
    for (size_t i = 0; i < 4; i++) {
        for (double t = 0.25; t < 6.0; t += 1.1) {
            assert_true(fabs(stats_ddf_pvalue_t(t, dfs[i]) - 2.0 * gsl_cdf_tdist_Q(t, dfs[i])) < 1e-9);
            assert_true(fabs(stats_ddf_pvalue_f(t, 3.0, dfs[i]) - gsl_cdf_fdist_Q(t, 3.0, dfs[i])) < 1e-11);
        }
        double q = stats_ddf_qt(0.975, dfs[i]);
        assert_true(fabs(stats_ddf_pvalue_t(q, dfs[i]) - 0.05) < 1e-12);
    }
    /* df = 1 and 2 quantiles in closed form. */
    assert_true(rm_rel(stats_ddf_qt(0.9, 1.0), tan(M_PI * 0.4)) < 1e-13);
    assert_true(rm_rel(stats_ddf_qt(0.2, 2.0), (0.4 - 1.0) / sqrt(2.0 * 0.2 * 0.8)) < 1e-13);
    assert_true(rm_rel(stats_ddf_qt(0.975, INFINITY), 1.959963984540054) < 1e-14);
    /* F far tail: R's pf for sim_main_REML's pitch_type row (4.17e-314, a subnormal). */
    double pf = stats_ddf_pvalue_f(410.5633568924392, 4.0, 6171.314563543452);
    assert_true(rm_rel(pf, 4.1689231667e-314) < 1e-6);
    assert_true(rm_rel(stats_ddf_pvalue_f(2.385, 2.0, INFINITY), exp(-2.385)) < 1e-14); /* chi2(2)/2 */
    assert_true(stats_ddf_pvalue_f(0.0, 2.0, 5.0) == 1.0 && stats_ddf_pvalue_f(INFINITY, 2.0, 5.0) == 0.0);
    assert_true(stats_ddf_pvalue_t(INFINITY, 5.0) == 0.0 && stats_ddf_pvalue_t(0.0, 5.0) == 1.0);
    /* bad arguments */
    assert_true(isnan(stats_ddf_pvalue_t(1.0, 0.0)) && isnan(stats_ddf_pvalue_t(NAN, 3.0)));
    assert_true(isnan(stats_ddf_pvalue_f(1.0, -1.0, 3.0)) && isnan(stats_ddf_pvalue_f(1.0, 1.0, 0.0)));
    assert_true(isnan(stats_ddf_qt(1.0, 3.0)) && isnan(stats_ddf_qt(0.5, -2.0)));
}

/* ---- error paths -------------------------------------------------------------------- */

typedef struct toy {
    int fail_dev, fail_vcov, nan_dev;
} toy;

/* A two-parameter toy devfun: smooth, convex, with vcov depending on both parameters. */
static int toy_dev(void *ctx, const double *vp, double *dev)
{
    const toy *t = ctx;
    if (t->fail_dev)
        return 7;
    *dev = t->nan_dev ? NAN : (vp[0] - 0.8) * (vp[0] - 0.8) * 3.0 + 40.0 * log(vp[1]) + 25.0 / (vp[1] * vp[1]);
    return 0;
}

static int toy_vcov(void *ctx, const double *vp, double *v)
{
    const toy *t = ctx;
    if (t->fail_vcov)
        return 3;
    double s2 = vp[1] * vp[1];
    v[0] = s2 * (1.0 + vp[0] * vp[0]);
    v[1] = v[2] = 0.1 * s2;
    v[3] = s2 * 0.5;
    return 0;
}

static void test_errors(void **state)
{
    (void)state;
    for (int c = 0; c < STATS_DDF_STATUS_COUNT; c++)
        assert_true(strlen(stats_ddf_strerror(c)) > 0 && strcmp(stats_ddf_strerror(c), "unknown status") != 0);
    assert_string_equal(stats_ddf_strerror(-1), "unknown status");
    assert_string_equal(stats_ddf_strerror(STATS_DDF_STATUS_COUNT), "unknown status");

    toy ty = {0, 0, 0};
    double beta[2] = {1.2, -0.4}, vp[2] = {0.8, 1.1}, vc[4];
    assert_int_equal(toy_vcov(&ty, vp, vc), 0);
    double x[6] = {1, 0.5, 1, -0.3, 1, 2.0};
    stats_ddf_model m = {.n = 3, .p = 2, .x = x, .beta = beta, .vcov = vc, .reml = 1, .sigma2 = 1.21, .nvarpar = 2,
                   .varpar = vp, .devfun_vp = toy_dev, .vcov_vp = toy_vcov, .ctx = &ty};
    stats_ddf_satt *s = NULL;
    assert_int_equal(stats_ddf_satt_alloc(NULL, &s), STATS_DDF_E_ARG);
    assert_int_equal(stats_ddf_satt_alloc(&m, NULL), STATS_DDF_E_ARG);
    stats_ddf_model bad = m;
    bad.sigma2 = 0.0;
    assert_int_equal(stats_ddf_satt_alloc(&bad, &s), STATS_DDF_E_ARG);
    bad = m;
    bad.devfun_vp = NULL;
    assert_int_equal(stats_ddf_satt_alloc(&bad, &s), STATS_DDF_E_ARG);
    ty.fail_dev = 1;
    assert_int_equal(stats_ddf_satt_alloc(&m, &s), STATS_DDF_E_CALLBACK);
    ty.fail_dev = 0;
    ty.fail_vcov = 1;
    assert_int_equal(stats_ddf_satt_alloc(&m, &s), STATS_DDF_E_CALLBACK);
    ty.fail_vcov = 0;
    ty.nan_dev = 1;
    assert_int_equal(stats_ddf_satt_alloc(&m, &s), STATS_DDF_E_NUMERIC);
    assert_null(s);
    ty.nan_dev = 0;
    assert_int_equal(stats_ddf_satt_alloc(&m, &s), STATS_DDF_OK);
    /* The toy in closed form: H = diag(6, d2/ds2 of 40 log s + 25/s^2) at (0.8, 1.1). */
    const double *a = stats_ddf_satt_vcov_varpar(s);
    double hs = -40.0 / (1.1 * 1.1) + 150.0 / pow(1.1, 4);
    assert_true(rm_rel(a[0], 2.0 / 6.0) < 1e-8 && fabs(a[1]) < 1e-8 && rm_rel(a[3], 2.0 / hs) < 1e-8);
    /* df of l = e_1: var = s^2 (1 + th^2), g = (2 th s^2, 2 s (1 + th^2)). */
    double l[2] = {1.0, 0.0}, var = 1.21 * 1.64, g0 = 2 * 0.8 * 1.21, g1 = 2 * 1.1 * 1.64;
    stats_ddf_ttest t;
    assert_int_equal(stats_ddf_satt_contrast(s, l, &t), STATS_DDF_OK);
    assert_true(rm_rel(t.df, 2 * var * var / (g0 * g0 * 2.0 / 6.0 + g1 * g1 * 2.0 / hs)) < 1e-8);
    assert_int_equal(stats_ddf_satt_contrast(NULL, l, &t), STATS_DDF_E_ARG);
    assert_int_equal(stats_ddf_satt_contrast(s, NULL, &t), STATS_DDF_E_ARG);
    double zero[2] = {0.0, 0.0}, nanl[2] = {NAN, 1.0};
    assert_int_equal(stats_ddf_satt_contrast(s, zero, &t), STATS_DDF_E_SINGULAR);
    assert_int_equal(stats_ddf_satt_contrast(s, nanl, &t), STATS_DDF_E_ARG);
    double dfv;
    assert_int_equal(stats_ddf_satt_df(NULL, l, &dfv), STATS_DDF_E_ARG);
    assert_int_equal(stats_ddf_satt_df(s, zero, &dfv), STATS_DDF_E_SINGULAR);
    stats_ddf_ftest f;
    assert_int_equal(stats_ddf_satt_ftest(s, zero, 1, &f), STATS_DDF_E_SINGULAR);
    assert_int_equal(stats_ddf_satt_ftest(s, l, 0, &f), STATS_DDF_E_ARG);
    /* A repeated row: rank 1, tested on its one direction with num_df 1. */
    double L2[4] = {1.0, 0.0, 2.0, 0.0};
    assert_int_equal(stats_ddf_satt_ftest(s, L2, 2, &f), STATS_DDF_OK);
    assert_true(f.num_df == 1.0 && rm_rel(f.f_value, t.t * t.t) < 1e-12 && rm_rel(f.den_df, t.df) < 1e-8);
    stats_ddf_satt_free(s);
    stats_ddf_satt_free(NULL);
    size_t nn = 9, nz = 9;
    stats_ddf_satt_hessian_notes(NULL, &nn, &nz);
    assert_true(nn == 0 && nz == 0);
    assert_null(stats_ddf_satt_vcov_varpar(NULL));

    /* Kenward-Roger argument errors. */
    size_t lev[3] = {0, 1, 1};
    double one[3] = {1, 1, 1}, sg = 0.7;
    stats_ddf_reterm term = {1, 2, lev, one, &sg};
    m.nterms = 1;
    m.terms = &term;
    stats_ddf_kr *k = NULL;
    assert_int_equal(stats_ddf_kr_alloc(&m, NULL), STATS_DDF_E_ARG);
    assert_int_equal(stats_ddf_kr_alloc(NULL, &k), STATS_DDF_E_ARG);
    bad = m;
    bad.reml = 0;
    assert_int_equal(stats_ddf_kr_alloc(&bad, &k), STATS_DDF_E_NOTREML);
    bad = m;
    bad.nterms = 0;
    assert_int_equal(stats_ddf_kr_alloc(&bad, &k), STATS_DDF_E_ARG);
    size_t badlev[3] = {0, 2, 1};
    stats_ddf_reterm tb = term;
    tb.level = badlev;
    bad = m;
    bad.terms = &tb;
    assert_int_equal(stats_ddf_kr_alloc(&bad, &k), STATS_DDF_E_ARG);
    double neg = -0.5;
    tb = term;
    tb.sigma = &neg;
    bad.terms = &tb;
    assert_int_equal(stats_ddf_kr_alloc(&bad, &k), STATS_DDF_E_SINGULAR);
    assert_null(k);
    assert_int_equal(stats_ddf_kr_alloc(&m, &k), STATS_DDF_OK);
    assert_int_equal(stats_ddf_kr_contrast(k, zero, &t), STATS_DDF_E_SINGULAR);
    assert_int_equal(stats_ddf_kr_contrast(k, NULL, &t), STATS_DDF_E_ARG);
    assert_int_equal(stats_ddf_kr_ftest(k, zero, 1, &f), STATS_DDF_E_SINGULAR);
    assert_int_equal(stats_ddf_kr_ftest(k, L2, 2, &f), STATS_DDF_E_SINGULAR); /* rank-deficient L */
    assert_int_equal(stats_ddf_kr_ftest(k, l, 0, &f), STATS_DDF_E_ARG);
    assert_int_equal(stats_ddf_kr_df(NULL, l, &dfv), STATS_DDF_E_ARG);
    stats_ddf_kr_free(k);
    stats_ddf_kr_free(NULL);
    assert_null(stats_ddf_kr_vcov_adj(NULL));

    /* Size caps: a crossed design whose one block has more columns than allowed. */
    {
        /* n x (n + 1) cells is above STATS_DDF_CONTAIN_MAX_CELLS, n columns above the KR cap */
        size_t n = STATS_DDF_KR_MAX_BLOCK_COLS + 2;
        while ((double)n * (double)(n + 1) <= (double)STATS_DDF_CONTAIN_MAX_CELLS)
            n += 500;
        size_t *la = malloc(n * sizeof *la), *lb2 = malloc(n * sizeof *lb2);
        double *ones = malloc(n * sizeof *ones), *xx = malloc(n * sizeof *xx);
        for (size_t i = 0; i < n; i++) {
            la[i] = i;
            lb2[i] = 0; /* one level shared by all: every observation in one block */
            ones[i] = 1.0;
            xx[i] = 1.0;
        }
        double s1 = 1.0, b1 = 0.3, v1 = 0.01;
        stats_ddf_reterm tt[2] = {{1, n, la, ones, &s1}, {1, 1, lb2, ones, &s1}};
        stats_ddf_model big = {.n = n, .p = 1, .x = xx, .beta = &b1, .vcov = &v1, .reml = 1, .sigma2 = 1.0,
                         .nterms = 2, .terms = tt};
        assert_int_equal(stats_ddf_kr_alloc(&big, &k), STATS_DDF_E_TOO_LARGE);
        size_t col0 = 0;
        stats_ddf_reffect e[2] = {{0, 1, &col0, 0, NULL}, {1, 1, &col0, 0, NULL}}; /* two groupings: dense */
        double df1;
        size_t c0 = 0;
        stats_ddf_term ft = {"(Intercept)", 1, &c0, 0, NULL, NULL, NULL, 0};
        assert_int_equal(stats_ddf_contain(&big, 1, &ft, 2, e, &df1), STATS_DDF_E_TOO_LARGE);
        /* one grouping: the blockwise path has no cap; n groups of one row leave no residual */
        assert_int_equal(stats_ddf_contain(&big, 1, &ft, 1, e, &df1), STATS_DDF_OK);
        assert_true(df1 == (double)(n - 1));
        free(la);
        free(lb2);
        free(ones);
        free(xx);
    }
    /* containment argument errors */
    {
        size_t c0 = 0, col0 = 0, col9 = 9;
        stats_ddf_term ft = {"(Intercept)", 1, &c0, 0, NULL, NULL, NULL, 0};
        stats_ddf_reffect e = {0, 1, &col0, 0, NULL}, e2 = {3, 1, &col0, 0, NULL}, e3 = {0, 1, &col9, 0, NULL};
        double df1;
        assert_int_equal(stats_ddf_contain(NULL, 1, &ft, 1, &e, &df1), STATS_DDF_E_ARG);
        assert_int_equal(stats_ddf_contain(&m, 1, &ft, 1, &e2, &df1), STATS_DDF_E_ARG);
        assert_int_equal(stats_ddf_contain(&m, 1, &ft, 1, &e3, &df1), STATS_DDF_E_ARG);
        assert_int_equal(stats_ddf_contain(&m, 1, &ft, 1, &e, NULL), STATS_DDF_E_ARG);
        assert_int_equal(stats_ddf_wald_contrast(2, beta, vc, l, 0.0, &t), STATS_DDF_E_ARG);
        assert_int_equal(stats_ddf_wald_contrast(2, beta, vc, zero, 5.0, &t), STATS_DDF_E_SINGULAR);
        assert_int_equal(stats_ddf_wald_ftest(2, beta, vc, zero, 1, 5.0, 1.0, &f), STATS_DDF_E_SINGULAR);
        assert_int_equal(stats_ddf_wald_ftest(2, beta, vc, l, 1, -1.0, 1.0, &f), STATS_DDF_E_ARG);
    }
    /* type 3 contrast errors */
    {
        double xs[6] = {1, 0.5, 1, -0.3, 1, 2.0}, xsing[6] = {1, 1, 1, 1, 1, 1}, Lo[4];
        size_t c0 = 0, c1 = 1, nr[2];
        static const char *const va[] = {"a"}, *const vb2[] = {"b"};
        stats_ddf_term t2[2] = {{"a", 1, &c1, 1, va, NULL, NULL, 0}, {"b", 1, &c0, 1, vb2, NULL, NULL, 0}};
        assert_int_equal(stats_ddf_type3_contrasts(3, 2, NULL, 0, NULL, NULL, 1, t2, Lo, nr), STATS_DDF_E_ARG);
        assert_int_equal(stats_ddf_type3_contrasts(3, 2, xsing, 0, NULL, NULL, 1, t2, Lo, nr), STATS_DDF_E_SINGULAR);
        assert_int_equal(stats_ddf_type3_contrasts(3, 2, xs, 0, NULL, NULL, 2, t2, Lo, nr), STATS_DDF_E_ARG); /* no rdX */
        size_t c7 = 7;
        stats_ddf_term tb2 = t2[0];
        tb2.coef = &c7;
        assert_int_equal(stats_ddf_type3_contrasts(3, 2, xs, 0, NULL, NULL, 1, &tb2, Lo, nr), STATS_DDF_E_ARG);
        /* single term: type 1, the Doolittle row of a slope after the intercept is (0, 1) */
        assert_int_equal(stats_ddf_type3_contrasts(3, 2, xs, 0, NULL, NULL, 1, t2, Lo, nr), STATS_DDF_OK);
        assert_true(nr[0] == 1 && Lo[0] == 0.0 && Lo[1] == 1.0);
    }
}

int main(void)
{
    struct CMUnitTest tests[sizeof records / sizeof records[0] + 7];
    size_t nt = 0;
    for (size_t i = 0; i < sizeof records / sizeof records[0]; i++) {
        struct CMUnitTest t = cmocka_unit_test_prestate(test_record, &records[i]);
        t.name = records[i].id;
        tests[nt++] = t;
    }
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_contain_intercept_within);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_contain_between);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_contain_random_slope);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_contain_split_plot);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_contain_unbalanced);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_tails);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_errors);
    return _cmocka_run_group_tests("ddf", tests, nt, NULL, NULL);
}
