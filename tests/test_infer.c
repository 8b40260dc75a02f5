/* test_infer.c - the inference leaf (stats/infer.c) without a database: each lme4 reference
 * record of ../shared/data/stats with a Type III table is fitted here from the CSV in memory
 * (stats_lmm_fit_formula, factor levels in the record's order), and infer's fixed-effect t tests
 * and Type III F tests (Satterthwaite; Kenward-Roger for REML fits) are compared with the
 * lmerTest / pbkrtest values of the record, at the tolerances test_fit.c uses for the same
 * records (not orth_slope: lme4 stopped early there, test_fit.c compares it with the tight
 * refit); emmeans of a factor are checked against the record's pairwise block.  A linear
 * model's tests are checked against closed forms (t = F for one coefficient, residual df),
 * and the error paths. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "ddf_refmodel.h"
#include "stats/formula.h"
#include "stats/infer.h"
#include "stats/lm.h"
#include "stats/lmm.h"

typedef struct rec_id {
    const char *stem, *id;
    double df_tol, vc_tol; /* df and (KR) variance-component tolerances, as test_fit.c */
} rec_id;

static rec_id records[] = {
    {"cake", "cake_add_REML", 1e-3, 1e-4},       {"cake", "cake_int_REML", 1e-3, 1e-4},
    {"cake", "cake_int_ML", 1e-3, 1e-4},         {"orthodont", "orth_int_REML", 1e-3, 1e-4},
    {"sleepstudy", "sleep_slope_REML", 1e-3, 1e-3},
    {"sleepstudy", "sleep_uncorr_ML", 1e-3, 1e-3}, {"ergostool", "ergo_REML", 1e-3, 1e-4},
    {"sim_cohort_6335", "sim_main_REML", 1e-3, 1e-4},
};

static int close_rel(double a, double b, double tol) { return fabs(a - b) <= tol * fmax(fabs(b), 1e-300); }

#define EXPECT(cond, ...)                                                                             \
    do {                                                                                              \
        if (!(cond)) {                                                                                \
            print_error(__VA_ARGS__);                                                                 \
            fail();                                                                                   \
        }                                                                                             \
    } while (0)

/* The record's CSV as design columns: factors (with the record's level order) and character
 * columns as text, the rest numeric. */
typedef struct frame_buf {
    stats_design_column cols[8];
    double *num[8];
    const char **text[8];
    const char **levels[8];
} frame_buf;

static void frame_free(frame_buf *b)
{
    for (size_t c = 0; c < 8; c++) {
        free(b->num[c]);
        free(b->text[c]);
        free(b->levels[c]);
    }
}

static void frame_build(const rm_csv *csv, const cJSON *columns, frame_buf *b, stats_design_frame *fr)
{
    memset(b, 0, sizeof *b);
    assert_true(csv->ncol <= 8);
    for (size_t c = 0; c < csv->ncol; c++) {
        const cJSON *col = rm_get(columns, csv->names[c]);
        const char *type = cJSON_GetStringValue(rm_get(col, "type"));
        stats_design_column *dc = &b->cols[c];
        dc->name = csv->names[c];
        if (!strcmp(type, "factor") || !strcmp(type, "character")) {
            b->text[c] = malloc(csv->nrow * sizeof *b->text[c]);
            for (size_t r = 0; r < csv->nrow; r++)
                b->text[c][r] = csv->cells[r][c];
            dc->type = STATS_DESIGN_TEXT;
            dc->text = b->text[c];
            const cJSON *lv = rm_get(col, "levels");
            if (lv) {
                size_t nl = (size_t)cJSON_GetArraySize(lv);
                b->levels[c] = malloc(nl * sizeof *b->levels[c]);
                for (size_t l = 0; l < nl; l++)
                    b->levels[c][l] = cJSON_GetArrayItem(lv, (int)l)->valuestring;
                dc->levels = b->levels[c];
                dc->nlevels = nl;
            }
        } else {
            b->num[c] = malloc(csv->nrow * sizeof *b->num[c]);
            for (size_t r = 0; r < csv->nrow; r++)
                b->num[c][r] = strtod(csv->cells[r][c], NULL);
            dc->type = STATS_DESIGN_NUMERIC;
            dc->num = b->num[c];
        }
    }
    *fr = (stats_design_frame){.n = csv->nrow, .ncol = csv->ncol, .cols = b->cols};
}

static void check_anova(const char *id, const stats_infer *ic, stats_infer_method method, const cJSON *rows, double df_tol)
{
    assert_int_equal(stats_infer_nterms(ic), (size_t)cJSON_GetArraySize(rows));
    for (size_t t = 0; t < stats_infer_nterms(ic); t++) {
        const cJSON *row = cJSON_GetArrayItem(rows, (int)t);
        stats_ddf_ftest f;
        stats_infer_error ie;
        assert_int_equal(stats_infer_anova(ic, method, t, &f, &ie), STATS_INFER_OK);
        assert_string_equal(stats_infer_term_label(ic, t), cJSON_GetStringValue(rm_get(row, "term")));
        EXPECT(f.num_df == rm_num(row, "num_df"), "%s %s: num_df %g\n", id, stats_infer_term_label(ic, t), f.num_df);
        EXPECT(close_rel(f.f_value, rm_num(row, "F_value"), 1e-3), "%s %s: F %.10g vs %.10g\n", id,
               stats_infer_term_label(ic, t), f.f_value, rm_num(row, "F_value"));
        EXPECT(close_rel(f.den_df, rm_num(row, "den_df"), df_tol), "%s %s: den_df %.10g vs %.10g\n", id,
               stats_infer_term_label(ic, t), f.den_df, rm_num(row, "den_df"));
        EXPECT(fabs(f.p_value - rm_num(row, "p_value")) <= 1e-4, "%s %s: p %.10g vs %.10g\n", id,
               stats_infer_term_label(ic, t), f.p_value, rm_num(row, "p_value"));
    }
}

static void test_record(void **state)
{
    const rec_id *r = *state;
    const char *id = r->id;
    char buf[1024], rel[256];
    snprintf(rel, sizeof rel, "data/stats/%s.ref.json", r->stem);
    TU_REQUIRE_SHARED(buf, rel);
    refmodel m;
    memset(&m, 0, sizeof m);
    char *text = rm_slurp(buf);
    assert_non_null(text);
    m.root = cJSON_Parse(text);
    free(text);
    assert_non_null(m.root);
    snprintf(rel, sizeof rel, "data/stats/%s.csv", r->stem);
    assert_true(tu_shared_path(buf, sizeof buf, rel));
    assert_int_equal(rm_csv_read(buf, &m.csv), 0);
    const cJSON *rec = NULL, *it;
    cJSON_ArrayForEach(it, rm_get(m.root, "models"))
        if (!strcmp(cJSON_GetStringValue(rm_get(it, "id")), id))
            rec = it;
    assert_non_null(rec);
    const char *ftext = cJSON_GetStringValue(rm_get(rec, "formula"));
    int reml = cJSON_IsTrue(rm_get(rec, "REML"));

    frame_buf fb;
    stats_design_frame fr;
    frame_build(&m.csv, rm_get(m.root, "columns"), &fb, &fr);
    stats_lmm_options lo;
    stats_lmm_options_default(&lo);
    lo.reml = reml;
    stats_lmm_fit *fit = NULL;
    stats_lmm_error le;
    assert_int_equal(stats_lmm_fit_formula(ftext, &fr, &lo, &fit, &le), STATS_LMM_OK);
    stats_formula *f = NULL;
    stats_formula_error fe;
    assert_int_equal(stats_formula_parse(ftext, &f, &fe), 0);

    stats_infer *sa = NULL, *kr = NULL;
    stats_infer_error ie;
    assert_int_equal(stats_infer_alloc_lmm(fit, f, STATS_INFER_SATTERTHWAITE, &sa, &ie), STATS_INFER_OK);
    check_anova(id, sa, STATS_INFER_SATTERTHWAITE, rm_get(rm_get(rec, "anova_type3_satterthwaite"), "rows"), r->df_tol);
    const cJSON *fixef = rm_get(rec, "fixef");
    for (size_t j = 0; j < stats_lmm_p(fit); j++) {
        const cJSON *row = cJSON_GetArrayItem(fixef, (int)j);
        stats_ddf_ttest t;
        assert_int_equal(stats_infer_coef(sa, STATS_INFER_SATTERTHWAITE, j, &t, &ie), STATS_INFER_OK);
        EXPECT(close_rel(t.estimate, rm_num(row, "estimate"), 1e-6) || fabs(t.estimate - rm_num(row, "estimate")) < 1e-9,
               "%s coef %zu: estimate %.12g\n", id, j, t.estimate);
        EXPECT(close_rel(t.df, rm_num(row, "df_satterthwaite"), r->df_tol), "%s coef %zu: df %.10g vs %.10g\n", id, j,
               t.df, rm_num(row, "df_satterthwaite"));
    }
    if (reml) {
        assert_int_equal(stats_infer_alloc_lmm(fit, f, STATS_INFER_KENWARD_ROGER, &kr, &ie), STATS_INFER_OK);
        check_anova(id, kr, STATS_INFER_KENWARD_ROGER, rm_get(rm_get(rec, "anova_type3_kenward_roger"), "rows"), r->vc_tol);
    }
    /* emmeans of the first categorical main effect against the record's pairwise block */
    const char *factors[8];
    size_t nf = 0;
    stats_infer_factors(sa, factors, &nf);
    const cJSON *pw = rm_get(rec, "pairwise");
    if (nf && pw && cJSON_GetArraySize(pw) > 0) {
        const cJSON *blk = cJSON_GetArrayItem(pw, 0), *sat = rm_get(blk, "satterthwaite");
        char spec[80];
        snprintf(spec, sizeof spec, "~%s", factors[0]);
        if (sat && !strcmp(cJSON_GetStringValue(rm_get(blk, "spec")), spec)) {
            stats_contrast_set *cs = NULL;
            assert_int_equal(stats_infer_emmeans(sa, STATS_INFER_SATTERTHWAITE, factors[0], NULL, 0, 0.95, STATS_CONTRAST_ADJUST_TUKEY,
                                           &cs, &ie),
                             STATS_INFER_OK);
            const cJSON *em = rm_get(sat, "emmeans");
            assert_int_equal(stats_contrast_nlevels(cs), (size_t)cJSON_GetArraySize(em));
            for (size_t i = 0; i < stats_contrast_nlevels(cs); i++) {
                const stats_contrast_row *e = stats_contrast_emmean(cs, i);
                const cJSON *want = cJSON_GetArrayItem(em, (int)i);
                assert_string_equal(e->label, cJSON_GetStringValue(rm_get(want, "level")));
                EXPECT(close_rel(e->estimate, rm_num(want, "emmean"), 1e-6), "%s emmean %s\n", id, e->label);
                EXPECT(close_rel(e->df, rm_num(want, "df"), r->df_tol), "%s emmean df %s: %.10g vs %.10g\n", id,
                       e->label, e->df, rm_num(want, "df"));
            }
            stats_contrast_set_free(cs);
        }
    }
    /* errors: a term or coefficient out of range, a factor without a grid */
    stats_ddf_ftest fbad;
    stats_ddf_ttest tbad;
    stats_contrast_set *cbad = NULL;
    assert_int_equal(stats_infer_anova(sa, STATS_INFER_SATTERTHWAITE, stats_infer_nterms(sa), &fbad, &ie), STATS_INFER_E_DATA);
    assert_int_equal(stats_infer_coef(sa, STATS_INFER_SATTERTHWAITE, stats_lmm_p(fit), &tbad, &ie), STATS_INFER_E_DATA);
    assert_int_equal(stats_infer_emmeans(sa, STATS_INFER_SATTERTHWAITE, "no_such_factor", NULL, 0, 0.95, STATS_CONTRAST_ADJUST_TUKEY,
                                   &cbad, &ie),
                     STATS_INFER_E_DATA);
    assert_non_null(strstr(ie.msg, "no_such_factor"));
    assert_null(stats_infer_term_label(sa, stats_infer_nterms(sa)));

    stats_infer_free(sa);
    stats_infer_free(kr);
    stats_formula_free(f);
    stats_lmm_free(fit);
    frame_free(&fb);
    rm_free(&m);
}

/* A linear model: every test on the residual df; the Type III F of a one-coefficient term is
 * the square of its t, and the trend of x in y ~ x is its coefficient. */
static void test_linear(void **state)
{
    (void)state;
    enum { N = 12 };
    double x[N], y[N];
    const char *g[N];
    for (size_t i = 0; i < N; i++) {
        x[i] = (double)i;
        g[i] = i % 3 == 0 ? "a" : i % 3 == 1 ? "b" : "c";
        y[i] = 1.5 + 0.7 * x[i] + (i % 3 == 1 ? 2.0 : 0.0) + (i % 4 == 0 ? 0.3 : -0.1);
    }
    stats_design_column cols[3] = {{.name = "y", .type = STATS_DESIGN_NUMERIC, .num = y},
                             {.name = "x", .type = STATS_DESIGN_NUMERIC, .num = x},
                             {.name = "g", .type = STATS_DESIGN_TEXT, .text = g}};
    stats_design_frame fr = {.n = N, .ncol = 3, .cols = cols};
    stats_formula *f = NULL;
    stats_formula_error fe;
    assert_int_equal(stats_formula_parse("y ~ x + g", &f, &fe), 0);
    stats_design *d = NULL;
    stats_design_error de;
    assert_int_equal(stats_design_build(f, &fr, &d, &de), STATS_DESIGN_OK);
    stats_lm_fit *lm = NULL;
    assert_int_equal(stats_lm_fit_design(d, NULL, &lm, NULL), 0);
    stats_infer *ic = NULL;
    stats_infer_error ie;
    assert_int_equal(stats_infer_alloc_lm(lm, f, &ic, &ie), STATS_INFER_OK);
    assert_int_equal(stats_infer_nterms(ic), 2);
    assert_string_equal(stats_infer_term_label(ic, 0), "x");
    stats_ddf_ttest t;
    stats_ddf_ftest F;
    assert_int_equal(stats_infer_coef(ic, STATS_INFER_KENWARD_ROGER, 1, &t, &ie), STATS_INFER_OK); /* method ignored */
    assert_true(t.df == (double)(N - 4));
    assert_true(fabs(t.estimate - stats_lm_beta(lm)[1]) == 0);
    assert_int_equal(stats_infer_anova(ic, STATS_INFER_SATTERTHWAITE, 0, &F, &ie), STATS_INFER_OK);
    assert_true(F.num_df == 1 && F.den_df == (double)(N - 4));
    assert_true(fabs(F.f_value - t.t * t.t) <= 1e-10 * F.f_value);
    const char *fac[2];
    size_t nf;
    stats_infer_factors(ic, fac, &nf);
    assert_int_equal(nf, 1);
    assert_string_equal(fac[0], "g");
    stats_infer_trend_row tr[3];
    size_t nr;
    assert_int_equal(stats_infer_trend(ic, "x", NULL, NULL, 0, 0.95, tr, 3, &nr, &ie), STATS_INFER_OK);
    assert_int_equal(nr, 1);
    assert_true(fabs(tr[0].estimate - stats_lm_beta(lm)[1]) <= 1e-12 * fabs(stats_lm_beta(lm)[1]));
    assert_true(tr[0].lower < tr[0].estimate && tr[0].estimate < tr[0].upper);
    assert_int_equal(stats_infer_trend(ic, "x", "g", NULL, 0, 0.95, tr, 3, &nr, &ie), STATS_INFER_OK);
    assert_int_equal(nr, 3); /* no interaction: the same slope at every level */
    for (size_t i = 0; i < 3; i++)
        assert_true(fabs(tr[i].estimate - stats_lm_beta(lm)[1]) <= 1e-12 * fabs(stats_lm_beta(lm)[1]));
    assert_int_equal(stats_infer_trend(ic, "x", "g", NULL, 0, 0.95, tr, 2, &nr, &ie), STATS_INFER_E_DATA);
    stats_design_at bad = {"g", 1};
    assert_int_equal(stats_infer_trend(ic, "x", NULL, &bad, 1, 0.95, tr, 3, &nr, &ie), STATS_INFER_E_USAGE);
    stats_infer *none = NULL;
    assert_int_equal(stats_infer_alloc_lm(NULL, f, &none, &ie), STATS_INFER_E_DATA);
    assert_int_equal(stats_infer_alloc_lmm(NULL, f, STATS_INFER_SATTERTHWAITE, &none, &ie), STATS_INFER_E_DATA);
    assert_null(none);
    stats_infer_free(NULL);
    stats_infer_free(ic);
    stats_lm_free(lm);
    stats_design_free(d);
    stats_formula_free(f);
}

int main(void)
{
    struct CMUnitTest tests[sizeof records / sizeof records[0] + 1];
    size_t nt = 0;
    for (size_t i = 0; i < sizeof records / sizeof records[0]; i++) {
        struct CMUnitTest t = cmocka_unit_test_prestate(test_record, &records[i]);
        t.name = records[i].id;
        tests[nt++] = t;
    }
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(test_linear);
    return _cmocka_run_group_tests("infer", tests, nt, NULL, NULL);
}
