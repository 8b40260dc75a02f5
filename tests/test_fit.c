/* test_fit.c - the statistics stage end to end (src/fit/fit.c; MODEL.md section 9).
 *
 * Every CSV of ../shared/data/stats is imported with ingest_table_csv, every reference model
 * is fitted through fit_run (levels of the fixed factors as in the record's `columns`), and
 * the JSON of the result (fit_result_json, parsed with cJSON) is compared with the lme4 /
 * lmerTest / pbkrtest / emmeans record at the tolerances below; then the stored tables are
 * read back and compared with the result.  Bad inputs: each a clear error, nothing written.
 * The descriptive rows of `compare` are checked against sums computed here from the CSV. */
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
#include "testutil.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_fit");
}

static int teardown(void **state)
{
    (void)state;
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

static void import(sqlite3 *db, const char *table, const char *csv)
{
    char path[512];
    if (!tu_shared_path(path, sizeof path, csv))
        fail_msg("missing %s", path);
    size_t n = 0;
    pl_err err;
    pl_clear(&err);
    int rc = ingest_table_csv(db, table, path, &n, &err);
    if (rc)
        fail_msg("import %s: %s", csv, err.msg);
    assert_true(n > 0);
}

static long long count_rows(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

static void exec(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK)
        fail_msg("%s: %s", sql, msg ? msg : "?");
}

/* ---- comparisons ------------------------------------------------------------------------ */

static double worst_rel_fixef, worst_rel_vc, worst_rel_df;

static void check_num(const char *id, const char *what, double got, double want, double rel, double abs_tol)
{
    if (isnan(want) && isnan(got))
        return;
    double d = fabs(got - want);
    if (!(d <= rel * fabs(want) || d <= abs_tol))
        fail_msg("%s %s: got %.17g want %.17g (diff %.3g, rel %.3g)", id, what, got, want, d,
                 want != 0 ? d / fabs(want) : d);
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
    const cJSON *v = jget(o, k);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

static double rel_diff(double a, double b) { return b != 0 ? fabs(a - b) / fabs(b) : fabs(a - b); }

/* Tolerances against the R references (README for the tight refit). */
typedef struct tol {
    double fixef, vc, df, p, crit;
} tol;

static void compare_fixef(const char *id, const cJSON *mine, const cJSON *ref, const tol *t, int kr)
{
    assert_int_equal(cJSON_GetArraySize(mine), cJSON_GetArraySize(ref));
    for (int j = 0; j < cJSON_GetArraySize(ref); j++) {
        const cJSON *a = cJSON_GetArrayItem(mine, j), *b = cJSON_GetArrayItem(ref, j);
        char what[160];
        assert_string_equal(jstr(a, "term"), jstr(b, "term"));
        snprintf(what, sizeof what, "%s estimate", jstr(b, "term"));
        check_num(id, what, jnum(a, "estimate"), jnum(b, "estimate"), t->fixef, 1e-12);
        snprintf(what, sizeof what, "%s std_error", jstr(b, "term"));
        check_num(id, what, jnum(a, "std_error"), jnum(b, "std_error"), t->fixef, 0);
        snprintf(what, sizeof what, "%s df", jstr(b, "term"));
        check_num(id, what, jnum(a, "df_satterthwaite"), jnum(b, "df_satterthwaite"), t->df, 0);
        snprintf(what, sizeof what, "%s t", jstr(b, "term"));
        check_num(id, what, jnum(a, "t_value"), jnum(b, "t_value"), t->fixef * 10, 1e-9);
        snprintf(what, sizeof what, "%s p", jstr(b, "term"));
        check_num(id, what, jnum(a, "p_satterthwaite"), jnum(b, "p_satterthwaite"), 0, t->p);
        worst_rel_fixef = fmax(worst_rel_fixef, rel_diff(jnum(a, "estimate"), jnum(b, "estimate")));
        worst_rel_df = fmax(worst_rel_df, rel_diff(jnum(a, "df_satterthwaite"), jnum(b, "df_satterthwaite")));
        if (kr) {
            /* The KR adjustment depends on the variance components, so it inherits their tolerance. */
            snprintf(what, sizeof what, "%s KR se", jstr(b, "term"));
            check_num(id, what, jnum(a, "se_kenward_roger"), jnum(b, "se_kenward_roger"), t->vc, 0);
            snprintf(what, sizeof what, "%s KR df", jstr(b, "term"));
            check_num(id, what, jnum(a, "df_kenward_roger"), jnum(b, "df_kenward_roger"), t->df, 0);
            snprintf(what, sizeof what, "%s KR p", jstr(b, "term"));
            check_num(id, what, jnum(a, "p_kenward_roger"), jnum(b, "p_kenward_roger"), 0, t->p);
        }
    }
}

static void compare_varcorr(const char *id, const cJSON *mine, const cJSON *ref, double vtol)
{
    assert_int_equal(cJSON_GetArraySize(mine), cJSON_GetArraySize(ref));
    for (int i = 0; i < cJSON_GetArraySize(ref); i++) {
        const cJSON *a = cJSON_GetArrayItem(mine, i), *b = cJSON_GetArrayItem(ref, i);
        assert_string_equal(jstr(a, "grp"), jstr(b, "grp"));
        const char *v1 = jstr(b, "var1"), *v2 = jstr(b, "var2");
        if (v1)
            assert_string_equal(jstr(a, "var1"), v1);
        else
            assert_null(jstr(a, "var1"));
        if (v2)
            assert_string_equal(jstr(a, "var2"), v2);
        else
            assert_null(jstr(a, "var2"));
        char what[160];
        snprintf(what, sizeof what, "varcorr %s %s %s", jstr(b, "grp"), v1 ? v1 : "", v2 ? v2 : "");
        /* A zero variance (Dyestuff2) is compared absolutely. */
        check_num(id, what, jnum(a, "vcov"), jnum(b, "vcov"), vtol, 1e-10);
        check_num(id, what, jnum(a, "sdcor"), jnum(b, "sdcor"), vtol, 1e-10);
        worst_rel_vc = fmax(worst_rel_vc, rel_diff(jnum(a, "vcov"), jnum(b, "vcov")));
    }
}

static void compare_anova(const char *id, const cJSON *mine, const cJSON *ref, const tol *t)
{
    const cJSON *ra = jget(mine, "rows"), *rb = jget(ref, "rows");
    assert_int_equal(cJSON_GetArraySize(ra), cJSON_GetArraySize(rb));
    for (int i = 0; i < cJSON_GetArraySize(rb); i++) {
        const cJSON *a = cJSON_GetArrayItem(ra, i), *b = cJSON_GetArrayItem(rb, i);
        assert_string_equal(jstr(a, "term"), jstr(b, "term"));
        check_num(id, "anova sum_sq", jnum(a, "sum_sq"), jnum(b, "sum_sq"), t->vc, 1e-9);
        check_num(id, "anova num_df", jnum(a, "num_df"), jnum(b, "num_df"), 1e-12, 0);
        check_num(id, "anova den_df", jnum(a, "den_df"), jnum(b, "den_df"), t->df, 0);
        check_num(id, "anova F", jnum(a, "F_value"), jnum(b, "F_value"), t->vc, 1e-9);
        check_num(id, "anova p", jnum(a, "p_value"), jnum(b, "p_value"), 0, t->p);
    }
}

static void compare_rows(const char *id, const char *what, const cJSON *mine, const cJSON *ref, const char *name_key,
                         const char *est_key, const tol *t)
{
    assert_int_equal(cJSON_GetArraySize(mine), cJSON_GetArraySize(ref));
    for (int i = 0; i < cJSON_GetArraySize(ref); i++) {
        const cJSON *a = cJSON_GetArrayItem(mine, i), *b = cJSON_GetArrayItem(ref, i);
        assert_string_equal(jstr(a, name_key), jstr(b, name_key));
        char w[200];
        snprintf(w, sizeof w, "%s %s", what, jstr(b, name_key));
        check_num(id, w, jnum(a, est_key), jnum(b, est_key), t->fixef, 1e-10);
        check_num(id, w, jnum(a, "SE"), jnum(b, "SE"), t->fixef, 0);
        check_num(id, w, jnum(a, "df"), jnum(b, "df"), t->df, 0);
        check_num(id, w, jnum(a, "t_ratio"), jnum(b, "t_ratio"), t->fixef * 10, 1e-9);
        check_num(id, w, jnum(a, "p_value"), jnum(b, "p_value"), 0, t->p);
        /* The limits move with the df through the t (or studentized range) quantile. */
        double width = jnum(b, "upper_CL") - jnum(b, "lower_CL");
        check_num(id, w, jnum(a, "lower_CL"), jnum(b, "lower_CL"), 0, t->df * width);
        check_num(id, w, jnum(a, "upper_CL"), jnum(b, "upper_CL"), 0, t->df * width);
    }
}

static void compare_pairwise(const char *id, const cJSON *mine, const cJSON *ref, const char *block, const tol *t)
{
    assert_int_equal(cJSON_GetArraySize(mine), cJSON_GetArraySize(ref));
    for (int q = 0; q < cJSON_GetArraySize(ref); q++) {
        const cJSON *a = cJSON_GetArrayItem(mine, q), *b = cJSON_GetArrayItem(ref, q);
        assert_string_equal(jstr(a, "spec"), jstr(b, "spec"));
        const cJSON *ba = jget(a, block), *bb = jget(b, block);
        compare_rows(id, "emmean", jget(ba, "emmeans"), jget(bb, "emmeans"), "level", "emmean", t);
        compare_rows(id, "pairwise", jget(ba, "pairwise_unadjusted"), jget(bb, "pairwise_unadjusted"), "contrast",
                     "estimate", t);
        compare_rows(id, "tukey", jget(ba, "pairwise_tukey"), jget(bb, "pairwise_tukey"), "contrast", "estimate", t);
    }
}

/* The stored tables hold exactly what the result says. */
static void check_stored(sqlite3 *db, const fit_result *r)
{
    char sql[256];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit WHERE id = %lld AND n_used = %zu AND n_dropped = %zu",
             r->id, r->n_used, r->n_dropped);
    assert_int_equal(count_rows(db, sql), 1);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT coalesce(reml_crit, deviance_ml), sigma, aic, singular FROM fit WHERE id = ?1",
                                        -1, &st, NULL), SQLITE_OK);
    sqlite3_bind_int64(st, 1, r->id);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_true(sqlite3_column_double(st, 0) == r->criterion);
    assert_true(sqlite3_column_double(st, 1) == r->sigma);
    assert_true(sqlite3_column_double(st, 2) == r->aic);
    assert_int_equal(sqlite3_column_int(st, 3), r->singular);
    sqlite3_finalize(st);
    for (size_t k = 0; k < r->ninference; k++) {
        const fit_inference *in = &r->inference[k];
        assert_int_equal(sqlite3_prepare_v2(db, "SELECT term, estimate, std_error, df, p_value FROM fit_fixef "
                                                "WHERE fit_id = ?1 AND method = ?2 ORDER BY ord", -1, &st, NULL),
                         SQLITE_OK);
        sqlite3_bind_int64(st, 1, r->id);
        sqlite3_bind_text(st, 2, fit_ddf_name(in->method), -1, SQLITE_STATIC);
        for (size_t j = 0; j < r->p; j++) {
            assert_int_equal(sqlite3_step(st), SQLITE_ROW);
            assert_string_equal((const char *)sqlite3_column_text(st, 0), in->coef[j].term);
            assert_true(sqlite3_column_double(st, 1) == in->coef[j].estimate);
            assert_true(sqlite3_column_double(st, 2) == in->coef[j].std_error);
            if (isfinite(in->coef[j].df))
                assert_true(sqlite3_column_double(st, 3) == in->coef[j].df);
            else
                assert_int_equal(sqlite3_column_type(st, 3), SQLITE_NULL);
        }
        assert_int_equal(sqlite3_step(st), SQLITE_DONE);
        sqlite3_finalize(st);
        snprintf(sql, sizeof sql, "SELECT count(*) FROM fit_anova WHERE fit_id = %lld AND method = '%s'", r->id,
                 fit_ddf_name(in->method));
        assert_int_equal(count_rows(db, sql), (long long)r->nanova);
        for (size_t q = 0; q < r->npairwise; q++) {
            const fit_pairwise *pw = &in->pairwise[q];
            assert_int_equal(sqlite3_prepare_v2(db, "SELECT contrast, estimate, p_tukey FROM fit_pairwise WHERE fit_id = ?1 "
                                                    "AND method = ?2 AND factor = ?3 ORDER BY ord", -1, &st, NULL),
                             SQLITE_OK);
            sqlite3_bind_int64(st, 1, r->id);
            sqlite3_bind_text(st, 2, fit_ddf_name(in->method), -1, SQLITE_STATIC);
            sqlite3_bind_text(st, 3, pw->factor, -1, SQLITE_STATIC);
            for (size_t c = 0; c < pw->ncontrasts; c++) {
                assert_int_equal(sqlite3_step(st), SQLITE_ROW);
                assert_string_equal((const char *)sqlite3_column_text(st, 0), pw->contrasts[c].contrast);
                assert_true(sqlite3_column_double(st, 1) == pw->contrasts[c].estimate);
                assert_true(sqlite3_column_double(st, 2) == pw->contrasts[c].p_tukey);
            }
            assert_int_equal(sqlite3_step(st), SQLITE_DONE);
            sqlite3_finalize(st);
            snprintf(sql, sizeof sql, "SELECT count(*) FROM fit_emmeans WHERE fit_id = %lld AND method = '%s'", r->id,
                     fit_ddf_name(in->method));
            assert_int_equal(count_rows(db, sql) >= (long long)pw->nlevels, 1);
        }
    }
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT grp, var1, vcov, sdcor FROM fit_varcomp WHERE fit_id = ?1 ORDER BY ord",
                                        -1, &st, NULL), SQLITE_OK);
    sqlite3_bind_int64(st, 1, r->id);
    for (size_t i = 0; i < r->nvarcomp; i++) {
        assert_int_equal(sqlite3_step(st), SQLITE_ROW);
        assert_string_equal((const char *)sqlite3_column_text(st, 0), r->varcomp[i].grp);
        assert_true(sqlite3_column_double(st, 2) == r->varcomp[i].vcov);
        assert_true(sqlite3_column_double(st, 3) == r->varcomp[i].sdcor);
    }
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit_group WHERE fit_id = %lld", r->id);
    assert_int_equal(count_rows(db, sql), (long long)r->ngroups);
}

static cJSON *result_json(const fit_result *r)
{
    sbuf b;
    sbuf_init(&b);
    fit_result_json(r, &b);
    assert_false(sbuf_failed(&b));
    cJSON *j = cJSON_Parse(sbuf_str(&b));
    if (!j)
        fail_msg("fit_result_json wrote invalid JSON: %.200s", sbuf_str(&b));
    sbuf_free(&b);
    return j;
}

/* Fits one reference record through the stage and compares. */
static void check_model(sqlite3 *db, const char *table, const cJSON *doc, const cJSON *m)
{
    const char *id = jstr(m, "id");
    int reml = cJSON_IsTrue(jget(m, "REML"));
    /* Level orders of the record's fixed factors (its `contrasts` names them). */
    const cJSON *contr = jget(m, "contrasts"), *cols = jget(doc, "columns");
    fit_level_order orders[8];
    const char *lv[8][16];
    size_t no = 0;
    const cJSON *c;
    cJSON_ArrayForEach(c, contr)
    {
        const cJSON *levels = jget(jget(cols, c->string), "levels");
        assert_true(no < 8 && cJSON_GetArraySize(levels) <= 16);
        size_t k = 0;
        const cJSON *l;
        cJSON_ArrayForEach(l, levels) lv[no][k++] = l->valuestring;
        orders[no] = (fit_level_order){.column = c->string, .levels = lv[no], .nlevels = k};
        no++;
    }
    fit_options o;
    fit_options_default(&o);
    o.reml = reml;
    o.ddf = reml ? FIT_DDF_KENWARD_ROGER : FIT_DDF_SATTERTHWAITE;
    o.orders = orders;
    o.norders = no;
    o.label = id;
    fit_result *r = NULL;
    pl_err err;
    pl_clear(&err);
    int rc = fit_run(db, table, jstr(m, "formula"), &o, &r, &err);
    if (rc)
        fail_msg("%s: %s", id, err.msg);
    assert_true(r->converged);
    cJSON *mine = result_json(r);

    int slope = strstr(jstr(m, "formula"), "(Days |") || strstr(jstr(m, "formula"), "(age |") ||
                strstr(jstr(m, "formula"), "0 + Days");
    const char *critkey = reml ? "REMLcrit" : "deviance_ML";
    double crit = jnum(mine, critkey), crit_ref = jnum(m, critkey);
    const cJSON *tight = jget(m, "tight_refit");
    int use_tight = strcmp(id, "orth_slope_ML") == 0 || crit < crit_ref - 1e-10;
    fprintf(stderr, "  %-18s crit %.10f  lme4 %+.2e  tight %+.2e%s\n", id, crit, crit - crit_ref,
            crit - jnum(tight, "objective"), use_tight ? "  (compared with tight_refit)" : "");
    assert_int_equal((int)jnum(mine, "nobs"), (int)jnum(m, "nobs"));
    const cJSON *g;
    cJSON_ArrayForEach(g, jget(m, "ngroups")) assert_int_equal((int)jnum(jget(mine, "ngroups"), g->string),
                                                               (int)g->valuedouble);
    assert_int_equal(cJSON_IsTrue(jget(mine, "singular")), cJSON_IsTrue(jget(m, "singular")));
    assert_int_equal((int)jnum(mine, "logLik_df"), (int)jnum(m, "logLik_df"));
    assert_true(cJSON_IsNull(jget(mine, reml ? "deviance_ML" : "REMLcrit")));

    tol t = {.fixef = 1e-6, .vc = slope ? 1e-3 : 1e-4, .df = 1e-3, .p = 1e-4, .crit = 1e-6};
    if (!use_tight) {
        check_num(id, "criterion", crit, crit_ref, 0, t.crit);
        check_num(id, "logLik", jnum(mine, "logLik"), jnum(m, "logLik"), 0, t.crit);
        check_num(id, "AIC", jnum(mine, "AIC"), jnum(m, "AIC"), 0, t.crit);
        check_num(id, "BIC", jnum(mine, "BIC"), jnum(m, "BIC"), 0, t.crit);
        check_num(id, "sigma", jnum(mine, "sigma"), jnum(m, "sigma"), t.vc, 0);
        compare_fixef(id, jget(mine, "fixef"), jget(m, "fixef"), &t, reml);
        compare_varcorr(id, jget(jget(mine, "varcorr"), "table"), jget(jget(m, "varcorr"), "table"), t.vc);
    }
    /* Against the tight refit: 1e-6 throughout (the README's suggestion). */
    tol tt = {.fixef = 1e-6, .vc = 1e-6, .df = 1e-5, .p = 1e-6, .crit = 1e-6};
    check_num(id, "criterion vs tight", crit, jnum(tight, "objective"), 0, tt.crit);
    check_num(id, "AIC vs tight", jnum(mine, "AIC"), jnum(tight, "AIC"), 0, tt.crit);
    compare_fixef(id, jget(mine, "fixef"), jget(tight, "fixef"), &tt, 0);
    compare_varcorr(id, jget(jget(mine, "varcorr"), "table"), jget(tight, "varcorr_table"), tt.vc);

    /* Type III tests and emmeans are only in the default-fit record; where that fit stopped
     * early (orth_slope_ML) they carry its error, so the tolerance widens to the distance. */
    tol ti = t;
    if (use_tight)
        ti = (tol){.fixef = 2e-3, .vc = 2e-3, .df = 2e-3, .p = 1e-3, .crit = 1e-4};
    compare_anova(id, jget(mine, "anova_type3_satterthwaite"), jget(m, "anova_type3_satterthwaite"), &ti);
    if (reml)
        compare_anova(id, jget(mine, "anova_type3_kenward_roger"), jget(m, "anova_type3_kenward_roger"), &ti);
    const cJSON *pw = cJSON_GetObjectItemCaseSensitive(m, "pairwise");
    if (pw && cJSON_GetArraySize(pw) > 0) {
        compare_pairwise(id, jget(mine, "pairwise"), pw, "satterthwaite", &ti);
        if (reml) {
            tol tk = ti;
            tk.fixef = ti.vc; /* KR SEs are adjusted: they follow the variance components */
            compare_pairwise(id, jget(mine, "pairwise"), pw, "kenward_roger", &tk);
        }
    } else {
        assert_int_equal(cJSON_GetArraySize(jget(mine, "pairwise")), 0);
    }
    check_stored(db, r);
    char sql[160];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit WHERE id = %lld AND label = '%s'", r->id, id);
    assert_int_equal(count_rows(db, sql), 1);
    cJSON_Delete(mine);
    fit_result_free(r);
}

static void check_dataset(const char *stem)
{
    char csv[128], ref[128], path[512];
    snprintf(csv, sizeof csv, "data/stats/%s.csv", stem);
    snprintf(ref, sizeof ref, "data/stats/%s.ref.json", stem);
    TU_REQUIRE_SHARED(path, ref);
    cJSON *doc = tu_read_json(path);
    assert_non_null(doc);
    char dbname[160];
    snprintf(dbname, sizeof dbname, "%s.db", stem);
    sqlite3 *db = open_db(dbname);
    import(db, stem, csv);
    const cJSON *m;
    long long n = 0;
    cJSON_ArrayForEach(m, jget(doc, "models"))
    {
        check_model(db, stem, doc, m);
        n++;
    }
    char sql[64];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit");
    assert_int_equal(count_rows(db, sql), n);
    db_close(db);
    cJSON_Delete(doc);
}

static void test_sleepstudy(void **state) { (void)state; check_dataset("sleepstudy"); }
static void test_dyestuff(void **state) { (void)state; check_dataset("dyestuff"); }
static void test_dyestuff2(void **state) { (void)state; check_dataset("dyestuff2"); }
static void test_penicillin(void **state) { (void)state; check_dataset("penicillin"); }
static void test_pastes(void **state) { (void)state; check_dataset("pastes"); }
static void test_cake(void **state) { (void)state; check_dataset("cake"); }
static void test_orthodont(void **state) { (void)state; check_dataset("orthodont"); }
static void test_ergostool(void **state) { (void)state; check_dataset("ergostool"); }
static void test_sim_cohort(void **state)
{
    (void)state;
    check_dataset("sim_cohort_6335");
    fprintf(stderr, "  worst relative difference from lme4: fixef %.2e, variance components %.2e, df %.2e\n",
            worst_rel_fixef, worst_rel_vc, worst_rel_df);
}

/* Runs a fit that must fail with `code` and a message containing `needle`, writing nothing. */
static void expect_fail(sqlite3 *db, const char *view, const char *formula_text, const fit_options *o, int code,
                        const char *needle)
{
    long long before = count_rows(db, "SELECT count(*) FROM fit");
    long long rows_before = count_rows(db, "SELECT (SELECT count(*) FROM fit_fixef) + (SELECT count(*) FROM fit_varcomp)");
    fit_result *r = (fit_result *)&r;
    pl_err err;
    pl_clear(&err);
    int rc = fit_run(db, view, formula_text, o, &r, &err);
    if (rc != code || !strstr(err.msg, needle))
        fail_msg("%s on %s: rc %d (want %d), message \"%s\" (want \"%s\")", formula_text, view, rc, code, err.msg, needle);
    assert_null(r);
    assert_int_equal(count_rows(db, "SELECT count(*) FROM fit"), before);
    assert_int_equal(count_rows(db, "SELECT (SELECT count(*) FROM fit_fixef) + (SELECT count(*) FROM fit_varcomp)"),
                     rows_before);
}

static void test_bad_input(void **state)
{
    (void)state;
    char path[512];
    TU_REQUIRE_SHARED(path, "data/stats/sleepstudy.csv");
    sqlite3 *db = open_db("bad.db");
    import(db, "sleepstudy", "data/stats/sleepstudy.csv");
    exec(db, "CREATE VIEW empty_v AS SELECT * FROM sleepstudy WHERE 0;"
             "CREATE VIEW null_v AS SELECT NULL AS Reaction, Days, Subject FROM sleepstudy;"
             "CREATE VIEW const_v AS SELECT 251.25 AS Reaction, Days, Subject FROM sleepstudy;"
             "CREATE VIEW twin_v AS SELECT Reaction, Days, Days AS Days2, Subject FROM sleepstudy;"
             "CREATE VIEW one_v AS SELECT Reaction, Days, 'S1' AS Subject FROM sleepstudy;"
             "CREATE VIEW text_v AS SELECT 'r' || Reaction AS Reaction, Days, Subject FROM sleepstudy;");
    fit_options o;
    fit_options_default(&o);
    const char *good = "Reaction ~ Days + (1 | Subject)";
    expect_fail(db, "empty_v", good, &o, PL_EDATA, "no rows");
    expect_fail(db, "null_v", good, &o, PL_EDATA, "all 180 rows have NULL");
    expect_fail(db, "const_v", good, &o, PL_EDATA, "onstant");
    expect_fail(db, "twin_v", "Reaction ~ Days + Days2 + (1 | Subject)", &o, PL_EDATA, "Days2");
    expect_fail(db, "one_v", good, &o, PL_EDATA, "Subject");
    expect_fail(db, "text_v", good, &o, PL_EDATA, "Reaction");
    expect_fail(db, "sleepstudy", "Reaction ~ Days + (1 | Subject", &o, PL_EUSAGE, "position");
    expect_fail(db, "sleepstudy", "Reaction ~ Days +", &o, PL_EUSAGE, "position");
    /* A formula without a random term is a linear model (test_fitstats.c); Kenward-Roger df
     * of a weighted mixed model are refused. */
    fit_options wo = o;
    wo.weights = "Days";
    wo.ddf = FIT_DDF_KENWARD_ROGER;
    expect_fail(db, "sleepstudy", good, &wo, PL_EUNSUPPORTED, "Kenward-Roger df of a weighted mixed model");
    expect_fail(db, "no_such_view", good, &o, PL_ENOTFOUND, "no view or table named no_such_view");
    expect_fail(db, "sleepstudy", "Reaction ~ Nights + (1 | Subject)", &o, PL_ENOTFOUND, "no column Nights");
    /* A name that would change the SQL is only ever looked up, never pasted in. */
    expect_fail(db, "sleepstudy\"; DROP TABLE sleepstudy; --", good, &o, PL_ENOTFOUND, "no view or table");
    assert_int_equal(count_rows(db, "SELECT count(*) FROM sleepstudy"), 180);
    /* Options that cannot apply. */
    o.reml = 0;
    o.ddf = FIT_DDF_KENWARD_ROGER;
    expect_fail(db, "sleepstudy", good, &o, PL_EUSAGE, "REML");
    fit_options_default(&o);
    o.ddf = (fit_ddf_method)17;
    expect_fail(db, "sleepstudy", good, &o, PL_EUSAGE, "df method");
    fit_options_default(&o);
    const char *lv[] = {"999"};
    fit_level_order lo = {.column = "Subject", .levels = lv, .nlevels = 1};
    o.orders = &lo;
    o.norders = 1;
    expect_fail(db, "sleepstudy", good, &o, PL_EUSAGE, "level \"999\" does not occur");
    lo.column = "Days";
    expect_fail(db, "sleepstudy", good, &o, PL_EUSAGE, "numeric; write factor(Days)");
    lo.column = "Weekday";
    expect_fail(db, "sleepstudy", good, &o, PL_EUSAGE, "no such column");
    fit_level_order two[2] = {{.column = "Subject", .levels = lv, .nlevels = 0},
                              {.column = "Subject", .levels = lv, .nlevels = 0}};
    o.orders = two;
    o.norders = 2;
    expect_fail(db, "sleepstudy", good, &o, PL_EUSAGE, "two level orders");
    /* A write that fails late (the variance components go in after the fit row and the fixed
     * effects) rolls the whole fit back. */
    exec(db, "CREATE TRIGGER refuse BEFORE INSERT ON fit_varcomp BEGIN SELECT RAISE(ABORT, 'refused by test'); END;");
    fit_options_default(&o);
    expect_fail(db, "sleepstudy", good, &o, PL_EDB, "refused by test");
    exec(db, "DROP TRIGGER refuse");
    fit_result *r = NULL;
    pl_err err;
    assert_int_equal(fit_run(db, "sleepstudy", good, NULL, NULL, &err), PL_EUSAGE);
    assert_int_equal(fit_run(db, NULL, good, NULL, &r, &err), PL_EUSAGE);
    assert_int_equal(fit_compare(db, "sleepstudy", "Reaction", "Days; DROP", "Subject", NULL, &r, &err), PL_EUSAGE);
    assert_int_equal(fit_compare(db, "sleepstudy", "Reaction", "Subject", "Subject", NULL, &r, &err), PL_EUSAGE);
    assert_int_equal(fit_compare(db, "sleepstudy", "Reaction", "Subject", "Subject", NULL, NULL, &err), PL_EUSAGE);
    assert_null(r);
    /* ddf names round trip; unknown ones are refused. */
    for (int m = 0; m < FIT_DDF_COUNT; m++) {
        fit_ddf_method back;
        assert_int_equal(fit_ddf_parse(fit_ddf_name((fit_ddf_method)m), &back), 0);
        assert_int_equal((int)back, m);
    }
    fit_ddf_method dummy;
    assert_int_equal(fit_ddf_parse("bonferroni", &dummy), -1);
    assert_null(fit_ddf_name(FIT_DDF_COUNT));
    assert_int_equal(count_rows(db, "SELECT count(*) FROM fit"), 0);
    fit_result_free(NULL);
    db_close(db);
}

/* Rows with NULL are dropped and counted; the fit equals the fit of the table without them. */
static void test_null_rows(void **state)
{
    (void)state;
    char path[512];
    TU_REQUIRE_SHARED(path, "data/stats/sleepstudy.csv");
    sqlite3 *db = open_db("nulls.db");
    import(db, "sleepstudy", "data/stats/sleepstudy.csv");
    exec(db, "CREATE VIEW holes AS SELECT CASE WHEN Days = 3 THEN NULL ELSE Reaction END AS Reaction, Days, Subject, "
             "CASE WHEN Subject = 308 THEN NULL ELSE 1 END AS unused FROM sleepstudy;"
             "CREATE TABLE kept AS SELECT * FROM sleepstudy WHERE Days <> 3;");
    fit_result *a = NULL, *b = NULL;
    pl_err err;
    assert_int_equal(fit_run(db, "holes", "Reaction ~ Days + (Days | Subject)", NULL, &a, &err), PL_OK);
    assert_int_equal(fit_run(db, "kept", "Reaction ~ Days + (Days | Subject)", NULL, &b, &err), PL_OK);
    assert_int_equal(a->n_used, 162);
    assert_int_equal(a->n_dropped, 18);
    assert_int_equal(b->n_dropped, 0);
    assert_string_equal(a->data_hash, b->data_hash);
    for (size_t j = 0; j < a->p; j++)
        assert_true(a->inference[0].coef[j].estimate == b->inference[0].coef[j].estimate);
    assert_true(a->criterion == b->criterion);
    assert_int_equal(count_rows(db, "SELECT count(*) FROM fit WHERE n_dropped = 18 AND view_name = 'holes'"), 1);
    fit_result_free(a);
    fit_result_free(b);
    db_close(db);
}

/* The empty string is a level like any other: stored as '' in the NOT NULL level columns
 * (emmeans, BLUPs), not as NULL, and the fit equals the fit with that level named. */
static void test_empty_level(void **state)
{
    (void)state;
    char path[512];
    TU_REQUIRE_SHARED(path, "data/stats/ergostool.csv");
    sqlite3 *db = open_db("empty_level.db");
    import(db, "ergo", "data/stats/ergostool.csv");
    exec(db, "CREATE VIEW blank AS SELECT effort, CASE WHEN Type = 'T1' THEN '' ELSE Type END AS Type,"
             " CASE WHEN Subject = 1 THEN '' ELSE CAST(Subject AS TEXT) END AS Subject FROM ergo;"
             "CREATE VIEW named AS SELECT effort, Type, CAST(Subject AS TEXT) AS Subject FROM ergo;");
    fit_result *a = NULL, *b = NULL;
    pl_err err;
    assert_int_equal(fit_run(db, "blank", "effort ~ Type + (1 | Subject)", NULL, &a, &err), PL_OK);
    assert_int_equal(fit_run(db, "named", "effort ~ Type + (1 | Subject)", NULL, &b, &err), PL_OK);
    assert_true(fabs(a->criterion - b->criterion) <= 1e-9 * fabs(b->criterion));
    assert_int_equal(count_rows(db, "SELECT count(*) FROM fit_emmeans e JOIN fit f ON f.id = e.fit_id"
                                    " WHERE f.view_name = 'blank' AND e.level = ''"),
                     1);
    assert_int_equal(count_rows(db, "SELECT count(*) FROM fit_ranef r JOIN fit f ON f.id = r.fit_id"
                                    " WHERE f.view_name = 'blank' AND r.level = ''"),
                     1);
    fit_result_free(a);
    fit_result_free(b);
    db_close(db);
}

/* compare: the per-level rows against sums computed here from the CSV, and the model part
 * against the reference record of the same model (ergoStool: effort ~ Type + (1 | Subject)). */
static void test_compare(void **state)
{
    (void)state;
    char path[512], refp[512];
    TU_REQUIRE_SHARED(path, "data/stats/sim_cohort_6335.csv");
    TU_REQUIRE_SHARED(refp, "data/stats/ergostool.ref.json");
    sqlite3 *db = open_db("compare.db");
    import(db, "cohort", "data/stats/sim_cohort_6335.csv");
    import(db, "ergo", "data/stats/ergostool.csv");
    const char *lv[] = {"FF", "SI", "SL", "CU", "CH"};
    fit_level_order lo = {.column = "pitch_type", .levels = lv, .nlevels = 5};
    fit_options o;
    fit_options_default(&o);
    o.orders = &lo;
    o.norders = 1;
    o.label = "types";
    fit_result *r = NULL;
    pl_err err;
    pl_clear(&err);
    if (fit_compare(db, "cohort", "elbow_varus_moment_nm", "pitch_type", "pitcher_id", &o, &r, &err))
        fail_msg("%s", err.msg);
    assert_string_equal(r->kind, "compare");
    assert_string_equal(r->formula, "elbow_varus_moment_nm ~ pitch_type + (1 | pitcher_id)");
    assert_int_equal(r->nlevel_stats, 5);
    /* Independent sums over the CSV: columns pitcher_id, pitch_type, pitch_number, lean, moment. */
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char line[512];
    assert_non_null(fgets(line, sizeof line, fp));
    double sum[5] = {0}, sum2[5] = {0};
    size_t n[5] = {0};
    char seen[5][200] = {{0}};
    while (fgets(line, sizeof line, fp)) {
        char pid[32], type[8];
        int num;
        double lean, y;
        assert_int_equal(sscanf(line, "P%31[0-9],%7[A-Z],%d,%lf,%lf", pid, type, &num, &lean, &y), 5);
        int k = 0;
        while (k < 5 && strcmp(lv[k], type) != 0)
            k++;
        assert_true(k < 5);
        n[k]++;
        sum[k] += y;
        sum2[k] += y * y;
        int who = atoi(pid);
        assert_true(who > 0 && who < 200);
        seen[k][who] = 1;
    }
    fclose(fp);
    for (int k = 0; k < 5; k++) {
        const fit_level_stat *ls = &r->level_stats[k];
        size_t groups = 0;
        for (int w = 0; w < 200; w++)
            groups += seen[k][w];
        double mean = sum[k] / (double)n[k];
        double sd = sqrt((sum2[k] - (double)n[k] * mean * mean) / (double)(n[k] - 1));
        assert_string_equal(ls->level, lv[k]);
        assert_int_equal(ls->n_obs, n[k]);
        assert_int_equal(ls->n_groups, groups);
        check_num("compare", "mean", ls->mean, mean, 1e-12, 0);
        check_num("compare", "sd", ls->sd, sd, 1e-9, 0);
    }
    assert_int_equal(r->npairwise, 1);
    assert_int_equal(r->inference[0].pairwise[0].ncontrasts, 10);
    assert_string_equal(r->inference[0].pairwise[0].contrasts[0].contrast, "FF - SI");
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit_level_summary WHERE fit_id = %lld AND factor = 'pitch_type' "
                              "AND n_groups = 181 AND n_obs = 1267", r->id);
    assert_int_equal(count_rows(db, sql), 5);
    check_stored(db, r);
    cJSON *mine = result_json(r);
    assert_int_equal(cJSON_GetArraySize(jget(mine, "level_summary")), 5);
    assert_string_equal(jstr(mine, "compare_factor"), "pitch_type");
    cJSON_Delete(mine);
    fit_result_free(r);

    /* The model part of compare is the reference's ergo_REML. */
    r = NULL;
    if (fit_compare(db, "ergo", "effort", "Type", "Subject", NULL, &r, &err))
        fail_msg("%s", err.msg);
    cJSON *doc = tu_read_json(refp);
    const cJSON *m = cJSON_GetArrayItem(jget(doc, "models"), 0);
    assert_string_equal(jstr(m, "id"), "ergo_REML");
    mine = result_json(r);
    tol t = {.fixef = 1e-6, .vc = 1e-4, .df = 1e-3, .p = 1e-4, .crit = 1e-6};
    check_num("compare ergo", "REMLcrit", jnum(mine, "REMLcrit"), jnum(m, "REMLcrit"), 0, 1e-6);
    compare_fixef("compare ergo", jget(mine, "fixef"), jget(m, "fixef"), &t, 0);
    compare_pairwise("compare ergo", jget(mine, "pairwise"), jget(m, "pairwise"), "satterthwaite", &t);
    for (size_t k = 0; k < 4; k++) {
        assert_int_equal(r->level_stats[k].n_groups, 9);
        assert_int_equal(r->level_stats[k].n_obs, 9);
        /* With one row per subject and level, the level mean is the emmean of a balanced design. */
        check_num("compare ergo", "mean", r->level_stats[k].mean, r->inference[0].pairwise[0].emmeans[k].emmean,
                  1e-12, 0);
    }
    cJSON_Delete(mine);
    cJSON_Delete(doc);
    fit_result_free(r);
    db_close(db);
}

/* Containment df by SAS's rule on a closed form: ergoStool (9 subjects x 4 types, one row
 * each): the intercept is contained in Subject, whose rank contribution beyond X is
 * 9 - 1 = 8; Type is in no random effect: residual df n - rank([X Z]) = 36 - 12 = 24.
 * A between-subject factor written as contained, (1 | Sex:Subject) in Orthodont, gets
 * subjects - rank of its between part = 27 - 2 = 25, and the within-subject age the residual
 * df 108 - rank([1 age Sex Z]) = 108 - (27 + 1) = 80. */
static void test_containment(void **state)
{
    (void)state;
    char path[512];
    TU_REQUIRE_SHARED(path, "data/stats/ergostool.csv");
    sqlite3 *db = open_db("contain.db");
    import(db, "ergo", "data/stats/ergostool.csv");
    import(db, "orth", "data/stats/orthodont.csv");
    fit_options o;
    fit_options_default(&o);
    o.ddf = FIT_DDF_CONTAINMENT;
    fit_result *r = NULL;
    pl_err err;
    if (fit_run(db, "ergo", "effort ~ Type + (1 | Subject)", &o, &r, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(r->ninference, 2);
    const fit_inference *in = &r->inference[1];
    assert_int_equal(in->method, FIT_DDF_CONTAINMENT);
    check_num("contain", "intercept df", in->coef[0].df, 8, 0, 1e-12);
    for (size_t j = 1; j < 4; j++) {
        check_num("contain", "Type df", in->coef[j].df, 24, 0, 1e-12);
        /* Same Wald statistic as Satterthwaite's, only the df differ. */
        check_num("contain", "t", in->coef[j].t_value, r->inference[0].coef[j].t_value, 1e-14, 0);
    }
    check_num("contain", "anova den df", in->anova[0].den_df, 24, 0, 1e-12);
    check_num("contain", "anova F", in->anova[0].f_value, r->inference[0].anova[0].f_value, 1e-9, 0);
    check_num("contain", "pairwise df", in->pairwise[0].contrasts[0].df, 24, 0, 1e-12);
    check_stored(db, r);
    cJSON *mine = result_json(r);
    check_num("contain", "json df", jnum(cJSON_GetArrayItem(jget(mine, "fixef"), 0), "df_containment"), 8, 0, 1e-12);
    assert_non_null(cJSON_GetObjectItemCaseSensitive(mine, "anova_type3_containment"));
    cJSON_Delete(mine);
    fit_result_free(r);

    if (fit_run(db, "orth", "distance ~ age + Sex + (1 | Sex:Subject)", &o, &r, &err))
        fail_msg("%s", err.msg);
    in = &r->inference[1];
    assert_string_equal(in->coef[2].term, "SexMale");
    check_num("contain", "intercept df", in->coef[0].df, 25, 0, 1e-12);
    check_num("contain", "age df", in->coef[1].df, 80, 0, 1e-12);
    check_num("contain", "Sex df", in->coef[2].df, 25, 0, 1e-12);
    fit_result_free(r);

    /* A random slope is two SAS effects, Subject and age*Subject: the intercept gets Subject's
     * contribution beyond X (27 - 2 = 25: the intercept and Sex lie in its span), age gets
     * age*Subject's (27 - 1 = 26: age itself is their sum), Sex, in neither, the residual
     * 108 - rank([X Z]) = 108 - 54 = 54. */
    if (fit_run(db, "orth", "distance ~ age + Sex + (age | Subject)", &o, &r, &err))
        fail_msg("%s", err.msg);
    in = &r->inference[1];
    check_num("contain slope", "intercept df", in->coef[0].df, 25, 0, 1e-12);
    check_num("contain slope", "age df", in->coef[1].df, 26, 0, 1e-12);
    check_num("contain slope", "Sex df", in->coef[2].df, 54, 0, 1e-12);
    fit_result_free(r);
    db_close(db);
}

/* Formula features through the stage, each against a value from outside it: I() rescaling
 * (the slope scales exactly, the REML criterion by 2 log 10), factor(x) with a relevel (balanced cell means from the CSV),
 * nesting (1 | batch/cask) = the reference's (1 | batch) + (1 | sample), and a fit whose
 * optimizer is stopped early (stored, flagged not converged). */
static void test_formula_features(void **state)
{
    (void)state;
    char path[512], refp[512];
    TU_REQUIRE_SHARED(path, "data/stats/sleepstudy.csv");
    TU_REQUIRE_SHARED(refp, "data/stats/pastes.ref.json");
    sqlite3 *db = open_db("features.db");
    import(db, "sleep", "data/stats/sleepstudy.csv");
    import(db, "pastes", "data/stats/pastes.csv");
    pl_err err;
    fit_result *a = NULL, *b = NULL;
    assert_int_equal(fit_run(db, "sleep", "Reaction ~ Days + (1 | Subject)", NULL, &a, &err), PL_OK);
    assert_int_equal(fit_run(db, "sleep", "Reaction ~ I(Days / 10) + (1 | Subject)", NULL, &b, &err), PL_OK);
    assert_string_equal(b->inference[0].coef[1].term, "I(Days/10)");
    check_num("I()", "slope per 10 days", b->inference[0].coef[1].estimate, 10 * a->inference[0].coef[1].estimate,
              1e-9, 0);
    /* REML's log det(X'V^-1 X) moves by 2 log 10 when a column is divided by 10. */
    check_num("I()", "criterion", b->criterion, a->criterion - 2 * log(10.0), 0, 1e-8);
    check_num("I()", "df", b->inference[0].coef[1].df, a->inference[0].coef[1].df, 1e-6, 0);
    fit_result_free(a);
    fit_result_free(b);

    /* factor(Days) with day 9 as reference: the intercept is the day-9 mean (balanced data). */
    const char *nine[] = {"9"};
    fit_level_order lo = {.column = "factor(Days)", .levels = nine, .nlevels = 1};
    fit_options o;
    fit_options_default(&o);
    o.orders = &lo;
    o.norders = 1;
    assert_int_equal(fit_run(db, "sleep", "Reaction ~ factor(Days) + (1 | Subject)", &o, &a, &err), PL_OK);
    assert_int_equal(a->p, 10);
    assert_string_equal(a->inference[0].coef[1].term, "factor(Days)0");
    assert_string_equal(a->inference[0].coef[9].term, "factor(Days)8");
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char line[256];
    double sum = 0;
    int n = 0;
    assert_non_null(fgets(line, sizeof line, fp));
    while (fgets(line, sizeof line, fp)) {
        double y, d;
        int subj;
        assert_int_equal(sscanf(line, "%lf,%lf,%d", &y, &d, &subj), 3);
        if (d == 9) {
            sum += y;
            n++;
        }
    }
    fclose(fp);
    assert_int_equal(n, 18);
    check_num("factor", "day-9 mean", a->inference[0].coef[0].estimate, sum / n, 1e-10, 0);
    assert_int_equal(a->npairwise, 1);
    assert_string_equal(a->inference[0].pairwise[0].factor, "factor(Days)");
    assert_string_equal(a->inference[0].pairwise[0].emmeans[0].level, "9");
    assert_int_equal(a->inference[0].pairwise[0].ncontrasts, 45);
    fit_result_free(a);

    /* Nested grouping. */
    cJSON *doc = tu_read_json(refp);
    const cJSON *m = cJSON_GetArrayItem(jget(doc, "models"), 0);
    assert_string_equal(jstr(m, "id"), "pastes_REML");
    assert_int_equal(fit_run(db, "pastes", "strength ~ 1 + (1 | batch/cask)", NULL, &a, &err), PL_OK);
    check_num("nested", "REMLcrit", a->criterion, jnum(m, "REMLcrit"), 0, 1e-6);
    assert_int_equal(a->ngroups, 2);
    assert_string_equal(a->groups[0].factor, "cask:batch");
    assert_int_equal(a->groups[0].nlevels, 30);
    assert_int_equal(a->groups[1].nlevels, 10);
    assert_int_equal(a->nanova, 0);
    assert_int_equal(a->npairwise, 0);
    fit_result_free(a);
    cJSON_Delete(doc);

    /* `||` is valid lme4 but outside the subset. */
    assert_int_equal(fit_run(db, "sleep", "Reaction ~ Days + (Days || Subject)", NULL, &a, &err), PL_EUNSUPPORTED);
    assert_null(a);

    /* An optimizer stopped after one iteration: stored, and flagged. */
    stats_lmm_options lmo;
    stats_lmm_options_default(&lmo);
    lmo.max_iter = 1;
    fit_options_default(&o);
    o.lmm = &lmo;
    assert_int_equal(fit_run(db, "sleep", "Reaction ~ Days + (Days | Subject)", &o, &a, &err), PL_OK);
    assert_int_equal(a->converged, 0);
    char sql[128];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM fit WHERE id = %lld AND converged = 0", a->id);
    assert_int_equal(count_rows(db, sql), 1);
    cJSON *mine = result_json(a);
    assert_true(cJSON_IsFalse(jget(jget(mine, "convergence"), "converged")));
    assert_true(cJSON_IsNull(jget(mine, "label")));
    cJSON_Delete(mine);
    fit_result_free(a);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sleepstudy), cmocka_unit_test(test_dyestuff),   cmocka_unit_test(test_dyestuff2),
        cmocka_unit_test(test_penicillin), cmocka_unit_test(test_pastes),     cmocka_unit_test(test_cake),
        cmocka_unit_test(test_orthodont),  cmocka_unit_test(test_ergostool), cmocka_unit_test(test_sim_cohort),
        cmocka_unit_test(test_bad_input),  cmocka_unit_test(test_null_rows), cmocka_unit_test(test_empty_level),
        cmocka_unit_test(test_compare),    cmocka_unit_test(test_containment),
        cmocka_unit_test(test_formula_features),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
