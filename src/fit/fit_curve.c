/* fit_curve.c - the curve-statistics stage: view -> columns -> stats/curve -> the curve
 * tables (fit_curve.h is the contract; schema/014_curve.sql the tables).
 *
 * Names are checked against the schema, then the rows are read into plain columns by the
 * stages' one view reader (fit/fit_fit_view.h: categorical text pooled, one copy per distinct
 * value), the points and trials numbered, and every result written with the statements of
 * sql/queries/curve_store.sql in one transaction. */
#include "fit/fit_curve.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/db.h"
#include "base/str.h"
#include "stats/formula.h"
#include "base/version.h"
#include "fit/fit_view.h"

#define FIT_CURVE_NSTMT 3

void fit_curve_options_default(fit_curve_options *o)
{
    memset(o, 0, sizeof *o);
    o->alpha = 0.05;
    o->two_tailed = 1;
    o->reml = 1;
    o->seed = 1;
}

void fit_curve_result_free(fit_curve_result *r)
{
    if (!r)
        return;
    free(r->view);
    free(r->outcome);
    free(r->formula);
    free(r->factor);
    free(r->level_a);
    free(r->level_b);
    free(r->contrast);
    free(r->label);
    free(r->block);
    stats_curve_result_free(r->res);
    free(r);
}

/* ---- reading ------------------------------------------------------------------------------ */

static int add_expr(fit_view_rows *d, const stats_formula_expr *e)
{
    if (!e)
        return 0;
    if (e->kind == STATS_FORMULA_EX_COLUMN && fit_view_rows_add(d, e->column))
        return -1;
    return add_expr(d, e->a) || add_expr(d, e->b) ? -1 : 0;
}

/* The columns read: [0] trial_id, [1] pct, then the formula's columns. */
static int columns_of(const stats_formula *f, fit_view_rows *d)
{
    int bad = fit_view_rows_add(d, "trial_id") || fit_view_rows_add(d, "pct") || fit_view_rows_add(d, f->response);
    for (size_t v = 0; !bad && v < f->nvars; v++)
        bad = f->vars[v].kind == STATS_FORMULA_VAR_EXPR ? add_expr(d, f->vars[v].expr) : fit_view_rows_add(d, f->vars[v].column);
    for (size_t r = 0; !bad && r < f->nranef; r++)
        for (size_t g = 0; !bad && g < f->ranef[r].ngroup; g++)
            bad = fit_view_rows_add(d, f->ranef[r].group[g]);
    return bad;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Sorted distinct values of v (n) into *out (*nout); index of each value by bisection. */
static int distinct(const double *v, size_t n, double **out, size_t *nout)
{
    double *s = malloc((n ? n : 1) * sizeof *s);
    if (!s)
        return -1;
    memcpy(s, v, n * sizeof *s);
    qsort(s, n, sizeof *s, cmp_dbl);
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (m == 0 || s[i] != s[m - 1])
            s[m++] = s[i];
    *out = s;
    *nout = m;
    return 0;
}

static size_t index_of(const double *s, size_t m, double x)
{
    size_t lo = 0, hi = m;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (s[mid] <= x)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* ---- storing ------------------------------------------------------------------------------ */

static void options_json(const fit_curve_options *o, const stats_lmm_options *lo, sbuf *b)
{
    sbuf_addf(b, "{\"reml\":%s,\"alpha\":", o->reml ? "true" : "false");
    sbuf_add_json_number(b, o->alpha);
    sbuf_addf(b, ",\"two_tailed\":%s,\"n_perm\":%zu,\"seed\":%llu,\"ddf\":\"satterthwaite\",\"df_rft\":\"min\","
                 "\"bonferroni\":true,\"optimizer\":{\"xtol\":",
              o->two_tailed ? "true" : "false", o->nperm, (unsigned long long)o->seed);
    sbuf_add_json_number(b, lo->xtol);
    sbuf_adds(b, ",\"gtol\":");
    sbuf_add_json_number(b, lo->gtol);
    sbuf_addf(b, ",\"max_iter\":%zu,\"max_eval\":%zu}}", lo->max_iter, lo->max_eval);
}

static int store(sqlite3 *db, fit_curve_result *r, const char *options, pl_err *err)
{
    sqlite3_stmt *st[FIT_CURVE_NSTMT];
    int rc = db_prepare_script(db, "sql/queries/curve_store.sql", st, FIT_CURVE_NSTMT, err);
    if (!rc)
        rc = db_begin(db, err);
    const stats_curve_result *c = r->res;
    if (!rc) {
        sqlite3_stmt *s = st[0];
        db_bind_text(s, 1, r->label);
        db_bind_text(s, 2, r->view);
        db_bind_text(s, 3, r->outcome);
        db_bind_text(s, 4, r->formula);
        db_bind_text(s, 5, r->factor);
        db_bind_text(s, 6, r->level_a);
        db_bind_text(s, 7, r->level_b);
        db_bind_text(s, 8, r->contrast);
        sqlite3_bind_int64(s, 9, (sqlite3_int64)c->npoints);
        sqlite3_bind_int64(s, 10, (sqlite3_int64)r->n_curves);
        sqlite3_bind_int64(s, 11, (sqlite3_int64)r->n_rows);
        sqlite3_bind_int64(s, 12, (sqlite3_int64)r->n_dropped);
        sqlite3_bind_int(s, 13, r->reml);
        db_bind_real(s, 14, r->alpha);
        sqlite3_bind_int(s, 15, r->two_tailed);
        db_bind_real(s, 16, c->fwhm);
        db_bind_real(s, 17, c->fwhm_pct);
        sqlite3_bind_int64(s, 18, (sqlite3_int64)c->ncurves_fwhm);
        db_bind_real(s, 19, c->df_rft);
        db_bind_real(s, 20, c->threshold_rft);
        db_bind_text(s, 21, c->nperm ? r->block : NULL);
        sqlite3_bind_int64(s, 22, (sqlite3_int64)c->nperm);
        if (c->nperm)
            sqlite3_bind_int64(s, 23, (sqlite3_int64)r->seed);
        db_bind_real(s, 24, c->threshold_perm);
        db_bind_text(s, 25, options);
        db_bind_text(s, 26, pitchlab_version());
        db_bind_text(s, 27, r->created_at);
        rc = db_step_reset(db, s, "storing the curve", err);
        if (!rc)
            r->id = (long long)sqlite3_last_insert_rowid(db);
    }
    for (size_t q = 0; !rc && q < c->npoints; q++) {
        const stats_curve_point *p = &c->points[q];
        sqlite3_stmt *s = st[1];
        sqlite3_bind_int64(s, 1, r->id);
        sqlite3_bind_int64(s, 2, (sqlite3_int64)q);
        db_bind_real(s, 3, p->pct);
        sqlite3_bind_int64(s, 4, (sqlite3_int64)p->n);
        db_bind_real(s, 5, p->estimate);
        db_bind_real(s, 6, p->se);
        db_bind_real(s, 7, p->df);
        db_bind_real(s, 8, p->t);
        db_bind_real(s, 9, p->p);
        sqlite3_bind_int(s, 10, p->converged);
        sqlite3_bind_int(s, 11, p->singular);
        sqlite3_bind_int64(s, 12, (sqlite3_int64)p->n_a);
        db_bind_real(s, 13, p->mean_a);
        db_bind_real(s, 14, p->sd_a);
        sqlite3_bind_int64(s, 15, (sqlite3_int64)p->n_b);
        db_bind_real(s, 16, p->mean_b);
        db_bind_real(s, 17, p->sd_b);
        rc = db_step_reset(db, s, "storing the curve points", err);
    }
    for (int m = 0; m < 2; m++)
        for (size_t k = 0; !rc && k < (m ? c->nclusters_perm : c->nclusters); k++) {
            const stats_curve_cluster *cl = m ? &c->clusters_perm[k] : &c->clusters[k];
            sqlite3_stmt *s = st[2];
            sqlite3_bind_int64(s, 1, r->id);
            db_bind_text(s, 2, m ? "permutation" : "rft");
            sqlite3_bind_int64(s, 3, (sqlite3_int64)k);
            sqlite3_bind_int(s, 4, cl->sign);
            db_bind_real(s, 5, cl->start_pct);
            db_bind_real(s, 6, cl->end_pct);
            db_bind_real(s, 7, cl->extent_pct);
            db_bind_real(s, 8, cl->extent_resels);
            db_bind_real(s, 9, cl->height);
            db_bind_real(s, 10, cl->p);
            rc = db_step_reset(db, s, "storing the curve clusters", err);
        }
    for (size_t k = 0; k < FIT_CURVE_NSTMT; k++)
        sqlite3_finalize(st[k]);
    if (!rc)
        rc = db_commit(db, err);
    if (rc) {
        db_rollback(db);
        r->id = 0;
    }
    return rc;
}

/* ---- the stage ---------------------------------------------------------------------------- */

/* "A - B" into two levels (spaces around the minus sign optional when neither level has one):
 * 0, -1 when the text is no contrast, -2 when out of memory. */
static int parse_contrast(const char *text, char **a, char **b)
{
    *a = *b = NULL;
    const char *m = strstr(text, " - ");
    size_t skip = 3;
    if (!m && (m = strchr(text, '-')) && !strchr(m + 1, '-'))
        skip = 1;
    if (!m)
        return -1;
    const char *s = text, *e = m;
    while (*s == ' ')
        s++;
    while (e > s && e[-1] == ' ')
        e--;
    const char *s2 = m + skip, *e2 = s2 + strlen(s2);
    while (*s2 == ' ')
        s2++;
    while (e2 > s2 && e2[-1] == ' ')
        e2--;
    if (e == s || e2 == s2)
        return -1;
    *a = malloc((size_t)(e - s) + 1);
    *b = malloc((size_t)(e2 - s2) + 1);
    if (!*a || !*b)
        return -2;
    memcpy(*a, s, (size_t)(e - s));
    (*a)[e - s] = '\0';
    memcpy(*b, s2, (size_t)(e2 - s2));
    (*b)[e2 - s2] = '\0';
    return 0;
}

/* Does column cd (n rows) hold the label lv? */
static int has_level(const fit_view_col *cd, size_t n, const char *lv)
{
    char buf[40];
    for (size_t i = 0; i < n; i++) {
        const char *v = cd->is_text ? cd->text[i] : (stats_formula_format_number(cd->num[i], buf, sizeof buf), buf);
        if (strcmp(v, lv) == 0)
            return 1;
    }
    return 0;
}

int fit_curve_run(sqlite3 *db, const char *view, const char *outcome, const char *rhs, const char *contrast,
                  const fit_curve_options *opt, fit_curve_result **out, pl_err *err)
{
    if (!out)
        return pl_fail(err, PL_EUSAGE, "curve: no result pointer");
    *out = NULL;
    if (!db || !view || !outcome || !rhs || !contrast)
        return pl_fail(err, PL_EUSAGE, "curve needs a database, a view, an outcome, a formula and a contrast");
    fit_curve_options o;
    if (opt)
        o = *opt;
    else
        fit_curve_options_default(&o);
    if (!(o.alpha > 0 && o.alpha < 1))
        return pl_fail(err, PL_EUSAGE, "--alpha %g is not between 0 and 1", o.alpha);
    while (*rhs == ' ')
        rhs++;
    if (*rhs != '~')
        return pl_fail(err, PL_EUSAGE, "--formula takes the right-hand side '~ X + (1 | G)', not \"%s\"", rhs);
    fit_curve_result *r = calloc(1, sizeof *r);
    if (!r)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    sbuf ft, ob;
    sbuf_init(&ft);
    sbuf_init(&ob);
    sbuf_addf(&ft, "%s %s", outcome, rhs);
    r->view = str_dup(view);
    r->outcome = str_dup(outcome);
    r->formula = str_dup(sbuf_str(&ft));
    r->contrast = str_dup(contrast);
    r->label = o.label ? str_dup(o.label) : NULL;
    r->alpha = o.alpha;
    r->two_tailed = o.two_tailed != 0;
    r->reml = o.reml != 0;
    r->seed = o.seed;
    db_now(r->created_at, sizeof r->created_at);
    int rc = PL_OK;
    if (sbuf_failed(&ft) || !r->view || !r->outcome || !r->formula || !r->contrast || (o.label && !r->label))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    int pc = rc ? 0 : parse_contrast(contrast, &r->level_a, &r->level_b);
    if (pc)
        rc = pc == -1 ? pl_fail(err, PL_EUSAGE, "--contrast takes 'LEVEL - LEVEL' (e.g. 'CB - FF'), not \"%s\"", contrast)
                      : pl_fail(err, PL_ENOMEM, "out of memory");
    stats_formula *f = NULL;
    stats_formula_error fe = {0};
    if (!rc) {
        int s = stats_formula_parse(r->formula, &f, &fe);
        if (s == STATS_FORMULA_E_SYNTAX)
            rc = pl_fail(err, PL_EUSAGE, "formula \"%s\": at position %zu: %s", r->formula, fe.pos, fe.msg);
        else if (s)
            rc = pl_fail(err, s == STATS_FORMULA_E_NOMEM ? PL_ENOMEM : s == STATS_FORMULA_E_UNSUPPORTED ? PL_EUNSUPPORTED : PL_EUSAGE,
                         "formula \"%s\": %s%s%s", r->formula, stats_formula_strerror(s), fe.msg[0] ? ": " : "", fe.msg);
    }
    fit_view_rows d;
    fit_view_rows_init(&d);
    if (!rc && !db_relation_exists(db, view))
        rc = pl_fail(err, PL_ENOTFOUND, "no view or table named %s (list them with: pitchlab sql)", view);
    if (!rc && columns_of(f, &d))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t c = 0; !rc && c < d.ncol; c++)
        if (!db_column_exists(db, view, d.col[c].name))
            rc = pl_fail(err, PL_ENOTFOUND, "%s has no column %s (%s)", view, d.col[c].name,
                         c < 2 ? "a curve view needs trial_id and pct" : "named by the formula");
    if (!rc)
        rc = fit_view_rows_read(db, view, &d, err);
    if (!rc && (d.col[0].is_text || d.col[1].is_text))
        rc = pl_fail(err, PL_EDATA, "%s: trial_id and pct must be numbers", view);
    if (!rc && d.n == 0)
        rc = d.dropped ? pl_fail(err, PL_EDATA, "%s: all %zu rows have NULL in a column of the formula", view, d.dropped)
                       : pl_fail(err, PL_EDATA, "%s has no rows", view);
    /* The contrast's factor: given, or the first categorical main effect with both levels. */
    size_t fcol = SIZE_MAX;
    for (size_t v = 0; !rc && v < f->nvars && fcol == SIZE_MAX; v++) {
        const stats_formula_var *fv = &f->vars[v];
        if (fv->kind == STATS_FORMULA_VAR_EXPR || (o.factor && strcmp(fv->column, o.factor) != 0))
            continue;
        for (size_t c = 2; c < d.ncol; c++)
            if (strcmp(d.col[c].name, fv->column) == 0 && (d.col[c].is_text || fv->kind == STATS_FORMULA_VAR_FACTOR) &&
                has_level(&d.col[c], d.n, r->level_a) && has_level(&d.col[c], d.n, r->level_b))
                fcol = c;
    }
    if (!rc && fcol == SIZE_MAX)
        rc = pl_fail(err, PL_EUSAGE, "contrast %s: no categorical variable of the formula%s%s has both levels %s and %s in %s",
                     contrast, o.factor ? " named " : "", o.factor ? o.factor : "", r->level_a, r->level_b, view);
    if (!rc && !(r->factor = str_dup(d.col[fcol].name)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc && o.nperm && f->nranef && f->ranef[0].ngroup != 1)
        rc = pl_fail(err, PL_EUNSUPPORTED, "--perm: the first random-effects term must group by one column (not %s)",
                     f->ranef[0].group_label);
    if (!rc && o.nperm && f->nranef && !(r->block = str_dup(f->ranef[0].group[0])))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");

    double *pcts = NULL, *ids = NULL;
    size_t npts = 0, ncur = 0;
    size_t *point = NULL, *curve = NULL;
    stats_design_column *dcols = NULL;
    if (!rc && (distinct(d.col[1].num, d.n, &pcts, &npts) || distinct(d.col[0].num, d.n, &ids, &ncur) ||
                !(point = malloc(d.n * sizeof *point)) || !(curve = malloc(d.n * sizeof *curve)) ||
                !(dcols = calloc(d.ncol - 2, sizeof *dcols))))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc && npts < 2)
        rc = pl_fail(err, PL_EDATA, "%s: the rows have %zu distinct pct value%s; a curve needs at least 2", view, npts,
                     npts == 1 ? "" : "s");
    if (!rc) {
        for (size_t i = 0; i < d.n; i++) {
            point[i] = index_of(pcts, npts, d.col[1].num[i]);
            curve[i] = index_of(ids, ncur, d.col[0].num[i]);
        }
        for (size_t c = 2; c < d.ncol; c++)
            dcols[c - 2] = (stats_design_column){.name = d.col[c].name, .type = d.col[c].is_text ? STATS_DESIGN_TEXT : STATS_DESIGN_NUMERIC,
                                           .num = d.col[c].num, .text = d.col[c].text};
        r->n_rows = d.n;
        r->n_dropped = d.dropped;
        r->n_curves = ncur;
        stats_lmm_options lo;
        stats_lmm_options_default(&lo);
        lo.reml = r->reml;
        options_json(&o, &lo, &ob);
        stats_design_frame fr = {.n = d.n, .ncol = d.ncol - 2, .cols = dcols};
        long cores = o.jobs > 0 ? o.jobs : sysconf(_SC_NPROCESSORS_ONLN);
        stats_curve_input in = {.formula = r->formula, .frame = &fr, .npoints = npts, .point = point, .point_pct = pcts,
                          .ncurves = ncur, .curve = curve, .factor = r->factor, .level_a = r->level_a,
                          .level_b = r->level_b, .alpha = o.alpha, .two_tailed = r->two_tailed, .nperm = o.nperm,
                          .seed = o.seed, .block = r->block, .jobs = cores > 0 ? (size_t)cores : 1, .lmm = &lo};
        stats_curve_error ce = {{0}};
        int s = stats_curve_run(&in, &r->res, &ce);
        if (s)
            rc = pl_fail(err, s == STATS_CURVE_E_NOMEM ? PL_ENOMEM : s == STATS_CURVE_E_FACTOR || s == STATS_CURVE_E_FORMULA ? PL_EUSAGE : PL_EDATA,
                         "%s: %s", view, ce.msg[0] ? ce.msg : stats_curve_strerror(s));
    }
    if (!rc && sbuf_failed(&ob))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc)
        rc = store(db, r, sbuf_str(&ob), err);
    free(pcts);
    free(ids);
    free(point);
    free(curve);
    free(dcols);
    fit_view_rows_free(&d);
    stats_formula_free(f);
    sbuf_free(&ft);
    sbuf_free(&ob);
    if (rc) {
        fit_curve_result_free(r);
        return rc;
    }
    *out = r;
    return PL_OK;
}

/* ---- JSON --------------------------------------------------------------------------------- */

static void jnum(sbuf *b, const char *k, double v, int comma)
{
    sbuf_add_json_string(b, k);
    sbuf_adds(b, ":");
    sbuf_add_json_number(b, v);
    if (comma)
        sbuf_adds(b, ",");
}

static void jstr(sbuf *b, const char *k, const char *v)
{
    sbuf_add_json_string(b, k);
    sbuf_adds(b, ":");
    if (v)
        sbuf_add_json_string(b, v);
    else
        sbuf_adds(b, "null");
    sbuf_adds(b, ",");
}

void fit_curve_result_json(const fit_curve_result *r, sbuf *b)
{
    const stats_curve_result *c = r->res;
    sbuf_addf(b, "{\"curve_id\":%lld,", r->id);
    jstr(b, "label", r->label);
    jstr(b, "view", r->view);
    jstr(b, "formula", r->formula);
    jstr(b, "factor", r->factor);
    jstr(b, "contrast", r->contrast);
    sbuf_addf(b, "\"n_rows\":%zu,\"n_dropped\":%zu,\"n_curves\":%zu,\"points\":[", r->n_rows, r->n_dropped, r->n_curves);
    for (size_t q = 0; q < c->npoints; q++) {
        const stats_curve_point *p = &c->points[q];
        sbuf_adds(b, q ? ",{" : "{");
        jnum(b, "pct", p->pct, 1);
        jnum(b, "estimate", p->estimate, 1);
        jnum(b, "se", p->se, 1);
        jnum(b, "df", p->df, 1);
        jnum(b, "t", p->t, 1);
        jnum(b, "p", p->p, 1);
        sbuf_addf(b, "\"n\":%zu,\"converged\":%s,", p->n, p->converged ? "true" : "false");
        jnum(b, "mean_a", p->mean_a, 1);
        jnum(b, "sd_a", p->sd_a, 1);
        jnum(b, "mean_b", p->mean_b, 1);
        jnum(b, "sd_b", p->sd_b, 0);
        sbuf_adds(b, "}");
    }
    sbuf_adds(b, "],");
    jnum(b, "fwhm", c->fwhm, 1);
    jnum(b, "fwhm_pct", c->fwhm_pct, 1);
    jnum(b, "df_rft", c->df_rft, 1);
    jnum(b, "alpha", r->alpha, 1);
    sbuf_addf(b, "\"two_tailed\":%s,", r->two_tailed ? "true" : "false");
    jnum(b, "threshold_rft", c->threshold_rft, 1);
    jnum(b, "threshold_perm", c->threshold_perm, 1);
    sbuf_addf(b, "\"n_perm\":%zu,", c->nperm);
    for (int m = 0; m < 2; m++) {
        sbuf_adds(b, m ? ",\"clusters_perm\":[" : "\"clusters\":[");
        for (size_t k = 0; k < (m ? c->nclusters_perm : c->nclusters); k++) {
            const stats_curve_cluster *cl = m ? &c->clusters_perm[k] : &c->clusters[k];
            sbuf_adds(b, k ? ",{" : "{");
            jnum(b, "start_pct", cl->start_pct, 1);
            jnum(b, "end_pct", cl->end_pct, 1);
            jnum(b, "extent_pct", cl->extent_pct, 1);
            sbuf_addf(b, "\"sign\":%d,", cl->sign);
            jnum(b, "p", cl->p, 0);
            sbuf_adds(b, "}");
        }
        sbuf_adds(b, "]");
    }
    sbuf_adds(b, "}");
}
