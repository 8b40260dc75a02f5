/* curve.c - mixed models over the pitch cycle, the contrast's t curve and its RFT and
 * permutation thresholds (curve.h is the contract; the 1-D formulas are in rft1d.h). */
#include "stats/curve.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_linalg.h>

#include "base/pool.h"
#include "stats/ddf.h"
#include "stats/formula.h"
#include "stats/rft1d.h"

static const char *const messages[STATS_CURVE_STATUS_COUNT] = {
    "ok",
    "out of memory",
    "invalid argument",
    "formula error",
    "the contrast's factor or level is not in the model",
    "a curve changes factor level or block along the cycle",
    "a fit failed",
    "smoothness undefined",
};

const char *stats_curve_strerror(int status)
{
    return status >= 0 && status < STATS_CURVE_STATUS_COUNT ? messages[status] : "unknown status";
}

static int fail(stats_curve_error *err, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(stats_curve_error *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* splitmix64 (Steele, Lea, Flood 2014): a small portable stream for the permutations. */
static uint64_t next_u64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in 0..n-1 without modulo bias. */
static size_t uniform_below(uint64_t *s, size_t n)
{
    uint64_t lim = UINT64_MAX - UINT64_MAX % (uint64_t)n, x;
    do
        x = next_u64(s);
    while (x >= lim);
    return (size_t)(x % (uint64_t)n);
}

static void shuffle(size_t *a, size_t n, uint64_t *s)
{
    for (size_t i = n; i > 1; i--) {
        size_t j = uniform_below(s, i), t = a[i - 1];
        a[i - 1] = a[j];
        a[j] = t;
    }
}

/* ---- the work of one run -------------------------------------------------------------- */

typedef struct work {
    const stats_curve_input *in;
    stats_formula *f;
    size_t fcol, bcol;            /* frame columns of the factor and the blocks */
    char label[300];              /* the factor's design label ("pitch_type", "factor(x)") */
    size_t *start, *rows;         /* rows of point q: rows[start[q] .. start[q+1]-1] */
    size_t maxrows;
    stats_design_column *cols;          /* the point's frame: columns over the point's rows */
    double **num;                 /* per column: the point's numeric values (or NULL) */
    const char ***text;           /* per column: the point's text values (or NULL) */
    size_t *rep;                  /* ncurves: one row of each curve */
    size_t *source;               /* ncurves: the curve whose label each curve takes */
    double *resid;                /* ncurves x npoints conditional residuals (NaN: absent) */
    signed char *side;            /* n: 0 level_a, 1 level_b, -1 other */
} work;

/* The buffers a point's frame is assembled in (one set per thread). */
static int alloc_buffers(work *w)
{
    const stats_design_frame *fr = w->in->frame;
    w->num = calloc(fr->ncol, sizeof *w->num);
    w->text = calloc(fr->ncol, sizeof *w->text);
    w->cols = calloc(fr->ncol, sizeof *w->cols);
    if (!w->num || !w->text || !w->cols)
        return -1;
    for (size_t c = 0; c < fr->ncol; c++) {
        w->cols[c] = fr->cols[c];
        if (fr->cols[c].type == STATS_DESIGN_TEXT)
            w->text[c] = malloc((w->maxrows ? w->maxrows : 1) * sizeof **w->text);
        else
            w->num[c] = malloc((w->maxrows ? w->maxrows : 1) * sizeof **w->num);
        if (fr->cols[c].type == STATS_DESIGN_TEXT ? !w->text[c] : !w->num[c])
            return -1;
    }
    return 0;
}

static void free_buffers(work *w)
{
    for (size_t c = 0; w->num && c < w->in->frame->ncol; c++)
        free(w->num[c]);
    for (size_t c = 0; w->text && c < w->in->frame->ncol; c++)
        free((void *)w->text[c]);
    free(w->num);
    free(w->text);
    free(w->cols);
    w->num = NULL;
    w->text = NULL;
    w->cols = NULL;
}

static void work_free(work *w)
{
    stats_formula_free(w->f);
    free(w->start);
    free(w->rows);
    free_buffers(w);
    free(w->rep);
    free(w->source);
    free(w->resid);
    free(w->side);
}

static int find_col(const stats_design_frame *fr, const char *name, size_t *c)
{
    for (size_t k = 0; k < fr->ncol; k++)
        if (strcmp(fr->cols[k].name, name) == 0) {
            *c = k;
            return 0;
        }
    return -1;
}

/* The factor's value of row i as the design labels it. */
static const char *value_label(const stats_design_column *c, size_t i, char buf[40])
{
    if (c->type == STATS_DESIGN_TEXT)
        return c->text[i];
    stats_formula_format_number(c->num[i], buf, 40);
    return buf;
}

static int same_value(const stats_design_column *c, size_t i, size_t j)
{
    return c->type == STATS_DESIGN_TEXT ? strcmp(c->text[i], c->text[j]) == 0 : c->num[i] == c->num[j];
}

static int work_init(work *w, const stats_curve_input *in, stats_curve_error *err)
{
    const stats_design_frame *fr = in->frame;
    size_t n = fr->n;
    w->in = in;
    stats_formula_error fe = {0};
    int s = stats_formula_parse(in->formula, &w->f, &fe);
    if (s == STATS_FORMULA_E_NOMEM)
        return fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    if (s)
        return fail(err, STATS_CURVE_E_FORMULA, "formula \"%s\": %s%s%s", in->formula, stats_formula_strerror(s),
                    fe.msg[0] ? ": " : "", fe.msg);
    if (find_col(fr, in->factor, &w->fcol))
        return fail(err, STATS_CURVE_E_FACTOR, "the data have no column %s (the contrast's factor)", in->factor);
    w->bcol = SIZE_MAX;
    if (in->nperm && in->block && find_col(fr, in->block, &w->bcol))
        return fail(err, STATS_CURVE_E_ARG, "permutation blocks: the data have no column %s", in->block);
    snprintf(w->label, sizeof w->label, fr->cols[w->fcol].type == STATS_DESIGN_TEXT ? "%s" : "factor(%s)", in->factor);

    w->start = calloc(in->npoints + 1, sizeof *w->start);
    w->rows = malloc((n ? n : 1) * sizeof *w->rows);
    w->rep = malloc(in->ncurves * sizeof *w->rep);
    w->source = malloc(in->ncurves * sizeof *w->source);
    w->resid = malloc(in->ncurves * in->npoints * sizeof *w->resid);
    w->side = malloc((n ? n : 1) * sizeof *w->side);
    if (!w->start || !w->rows || !w->rep || !w->source || !w->resid || !w->side)
        return fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    for (size_t i = 0; i < n; i++) {
        if (in->point[i] >= in->npoints || in->curve[i] >= in->ncurves)
            return fail(err, STATS_CURVE_E_ARG, "row %zu: point or curve index out of range", i + 1);
        w->start[in->point[i] + 1]++;
    }
    for (size_t q = 0; q < in->npoints; q++) {
        if (w->start[q + 1] > w->maxrows)
            w->maxrows = w->start[q + 1];
        w->start[q + 1] += w->start[q];
    }
    size_t *fill = calloc(in->npoints, sizeof *fill);
    if (!fill)
        return fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    for (size_t i = 0; i < n; i++)
        w->rows[w->start[in->point[i]] + fill[in->point[i]]++] = i;
    free(fill);
    if (alloc_buffers(w))
        return fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    /* One row per curve; every row of a curve must carry its factor level and block. */
    for (size_t k = 0; k < in->ncurves; k++)
        w->rep[k] = SIZE_MAX;
    const stats_design_column *fc = &fr->cols[w->fcol];
    for (size_t i = 0; i < n; i++) {
        size_t k = in->curve[i];
        if (w->rep[k] == SIZE_MAX) {
            w->rep[k] = i;
            continue;
        }
        if (!same_value(fc, i, w->rep[k]))
            return fail(err, STATS_CURVE_E_LABELS, "curve %zu has more than one level of %s along the cycle", k + 1, in->factor);
        if (in->nperm && w->bcol != SIZE_MAX && !same_value(&fr->cols[w->bcol], i, w->rep[k]))
            return fail(err, STATS_CURVE_E_LABELS, "curve %zu has more than one value of %s along the cycle", k + 1, in->block);
    }
    for (size_t k = 0; k < in->ncurves; k++) {
        if (w->rep[k] == SIZE_MAX)
            return fail(err, STATS_CURVE_E_ARG, "curve %zu has no rows", k + 1);
        w->source[k] = k;
    }
    for (size_t i = 0; i < n; i++) {
        char buf[40];
        const char *v = value_label(fc, i, buf);
        w->side[i] = strcmp(v, in->level_a) == 0 ? 0 : strcmp(v, in->level_b) == 0 ? 1 : -1;
    }
    for (size_t x = 0; x < in->ncurves * in->npoints; x++)
        w->resid[x] = NAN;
    return STATS_CURVE_OK;
}

/* The frame of point q, the factor of each curve taken from curve source[curve]. */
static void point_frame(work *w, size_t q, stats_design_frame *out)
{
    const stats_design_frame *fr = w->in->frame;
    size_t a = w->start[q], m = w->start[q + 1] - a;
    for (size_t c = 0; c < fr->ncol; c++) {
        const stats_design_column *src = &fr->cols[c];
        for (size_t r = 0; r < m; r++) {
            size_t i = w->rows[a + r];
            if (c == w->fcol)
                i = w->rep[w->source[w->in->curve[i]]];
            if (src->type == STATS_DESIGN_TEXT)
                w->text[c][r] = src->text[i];
            else
                w->num[c][r] = src->num[i];
        }
        if (src->type == STATS_DESIGN_TEXT)
            w->cols[c].text = w->text[c];
        else
            w->cols[c].num = w->num[c];
    }
    *out = (stats_design_frame){.n = m, .ncol = fr->ncol, .cols = w->cols};
}

static int cb_devfun(void *ctx, const double *varpar, double *dev) { return stats_lmm_devfun_varpar(ctx, varpar, dev); }
static int cb_vcov(void *ctx, const double *varpar, double *vcov) { return stats_lmm_vcov_varpar(ctx, varpar, vcov); }

/* The outcome's mean and SD per level at point q (rows of the frame fr, outcome y). */
static void level_stats(const work *w, size_t q, const double *y, size_t n, stats_curve_point *pt)
{
    double sum[2] = {0, 0}, ssq[2] = {0, 0};
    size_t cnt[2] = {0, 0};
    for (size_t r = 0; r < n; r++) {
        int sd = w->side[w->rows[w->start[q] + r]];
        if (sd >= 0) {
            sum[sd] += y[r];
            cnt[sd]++;
        }
    }
    for (size_t r = 0; r < n; r++) {
        int sd = w->side[w->rows[w->start[q] + r]];
        if (sd >= 0) {
            double dv = y[r] - sum[sd] / (double)cnt[sd];
            ssq[sd] += dv * dv;
        }
    }
    pt->n_a = cnt[0];
    pt->n_b = cnt[1];
    pt->mean_a = cnt[0] ? sum[0] / (double)cnt[0] : NAN;
    pt->mean_b = cnt[1] ? sum[1] / (double)cnt[1] : NAN;
    pt->sd_a = cnt[0] > 1 ? sqrt(ssq[0] / (double)(cnt[0] - 1)) : NAN;
    pt->sd_b = cnt[1] > 1 ? sqrt(ssq[1] / (double)(cnt[1] - 1)) : NAN;
}

/* The contrast vector level_a - level_b of the factor's reference grid into *lout (p values,
 * the caller frees it). */
static int contrast_vector(const work *w, const stats_design *d, size_t q, double **lout, stats_curve_error *err)
{
    const stats_curve_input *in = w->in;
    size_t p = stats_design_p(d), nl = 0, ia = SIZE_MAX, ib = SIZE_MAX;
    *lout = NULL;
    if (stats_design_ref_grid_size(d, w->label, &nl) != STATS_DESIGN_OK)
        return fail(err, STATS_CURVE_E_FACTOR, "%s is not a factor term of the formula", w->label);
    for (size_t k = 0; k < nl; k++) {
        const char *lv = stats_design_factor_level(d, w->label, k);
        if (lv && strcmp(lv, in->level_a) == 0)
            ia = k;
        if (lv && strcmp(lv, in->level_b) == 0)
            ib = k;
    }
    if (ia == SIZE_MAX || ib == SIZE_MAX || ia == ib)
        return fail(err, STATS_CURVE_E_FACTOR, "point %zu (%g %%): %s has no level \"%s\"", q, in->point_pct[q], w->label,
                    ia == SIZE_MAX ? in->level_a : in->level_b);
    double *L = malloc(nl * p * sizeof *L), *l = malloc((p ? p : 1) * sizeof *l);
    stats_design_error de = {{0}};
    if (!L || !l) {
        free(L);
        free(l);
        return fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    }
    if (stats_design_ref_grid(d, w->label, L, &de)) {
        free(L);
        free(l);
        return fail(err, STATS_CURVE_E_FACTOR, "reference grid of %s: %s", w->label, de.msg);
    }
    for (size_t j = 0; j < p; j++)
        l[j] = L[ia * p + j] - L[ib * p + j];
    free(L);
    *lout = l;
    return STATS_CURVE_OK;
}

/* A formula without a random-effects term: ordinary least squares (R's lm), t with the
 * residual df n - p, residuals y - X beta. */
static int fit_point_lm(work *w, size_t q, int full, const stats_design *d, stats_curve_point *pt, stats_curve_error *err)
{
    const stats_curve_input *in = w->in;
    size_t n = stats_design_n(d), p = stats_design_p(d);
    if (n <= p)
        return fail(err, STATS_CURVE_E_FIT, "point %zu (%g %%): %zu rows for %zu coefficients", q, in->point_pct[q], n, p);
    const double *X = stats_design_X(d), *y = stats_design_y(d);
    double *l = NULL, *A = calloc(p * p, sizeof *A), *b = calloc(p, sizeof *b);
    int rc = A && b ? contrast_vector(w, d, q, &l, err) : fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    if (!rc) {
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < p; j++) {
                b[j] += X[i * p + j] * y[i];
                for (size_t k = 0; k <= j; k++)
                    A[j * p + k] += X[i * p + j] * X[i * p + k];
            }
        for (size_t j = 0; j < p; j++)
            for (size_t k = 0; k < j; k++)
                A[k * p + j] = A[j * p + k];
        gsl_matrix_view Am = gsl_matrix_view_array(A, p, p);
        gsl_vector_view bv = gsl_vector_view_array(b, p);
        /* GSL's status codes report failures (the program turns GSL's aborting handler off). */
        int gs = gsl_linalg_cholesky_decomp1(&Am.matrix);
        if (!gs)
            gs = gsl_linalg_cholesky_svx(&Am.matrix, &bv.vector);
        if (!gs)
            gs = gsl_linalg_cholesky_invert(&Am.matrix);
        if (gs)
            rc = fail(err, STATS_CURVE_E_FIT, "point %zu (%g %%): X'X is not positive definite", q, in->point_pct[q]);
    }
    if (!rc) {
        double rss = 0;
        for (size_t i = 0; i < n; i++) {
            double e = y[i];
            for (size_t j = 0; j < p; j++)
                e -= X[i * p + j] * b[j];
            rss += e * e;
            if (full)
                w->resid[in->curve[w->rows[w->start[q] + i]] * in->npoints + q] = e;
        }
        double df = (double)(n - p), s2 = rss / df, est = 0, var = 0;
        for (size_t j = 0; j < p; j++) {
            est += l[j] * b[j];
            for (size_t k = 0; k < p; k++)
                var += l[j] * A[j * p + k] * l[k];
        }
        pt->estimate = est;
        pt->se = sqrt(s2 * var);
        pt->df = df;
        pt->t = est / pt->se;
        pt->p = 2 * gsl_cdf_tdist_Q(fabs(pt->t), df);
        pt->n = n;
        pt->pct = in->point_pct[q];
        pt->converged = 1;
        pt->singular = 0;
        if (full)
            level_stats(w, q, y, n, pt);
    }
    free(A);
    free(b);
    free(l);
    return rc;
}

/* Fits point q.  full: Satterthwaite df, conditional residuals and level statistics into
 * *pt and w->resid; otherwise only pt->estimate, se and t. */
static int fit_point(work *w, size_t q, int full, stats_curve_point *pt, stats_curve_error *err)
{
    const stats_curve_input *in = w->in;
    stats_design_frame fr;
    point_frame(w, q, &fr);
    stats_design *d = NULL;
    stats_lmm_fit *fit = NULL;
    double *l = NULL, *varpar = NULL;
    stats_ddf_satt *satt = NULL;
    stats_design_error de = {{0}};
    stats_lmm_error le = {0};
    int rc = STATS_CURVE_OK, s;
    if (fr.n == 0)
        return fail(err, STATS_CURVE_E_FIT, "point %zu (%g %%): no rows", q, in->point_pct[q]);
    if ((s = stats_design_build(w->f, &fr, &d, &de)))
        return fail(err, s == STATS_DESIGN_E_NOMEM ? STATS_CURVE_E_NOMEM : STATS_CURVE_E_FIT, "point %zu (%g %%): %s", q,
                    in->point_pct[q], de.msg[0] ? de.msg : stats_design_strerror(s));
    if (w->f->nranef == 0) {
        rc = fit_point_lm(w, q, full, d, pt, err);
        stats_design_free(d);
        return rc;
    }
    s = stats_lmm_fit_design(d, in->lmm, &fit, &le);
    if (s && s != STATS_LMM_E_NO_CONVERGENCE) {
        stats_design_free(d);
        return fail(err, s == STATS_LMM_E_NOMEM ? STATS_CURVE_E_NOMEM : STATS_CURVE_E_FIT, "point %zu (%g %%): %s%s%s", q,
                    in->point_pct[q], stats_lmm_strerror(s), le.msg[0] ? ": " : "", le.msg);
    }
    size_t p = stats_lmm_p(fit);
    rc = contrast_vector(w, d, q, &l, err);
    if (!rc) {
        const double *beta = stats_lmm_beta(fit), *V = stats_lmm_vcov(fit);
        double est = 0, var = 0;
        for (size_t j = 0; j < p; j++) {
            est += l[j] * beta[j];
            for (size_t k = 0; k < p; k++)
                var += l[j] * V[j * p + k] * l[k];
        }
        pt->estimate = est;
        pt->se = sqrt(var);
        pt->t = est / pt->se;
        pt->n = fr.n;
        pt->pct = in->point_pct[q];
        pt->converged = stats_lmm_convergence_info(fit)->converged != 0;
        pt->singular = stats_lmm_singular(fit) != 0;
    }
    if (!rc && full) {
        size_t nvp = stats_lmm_nvarpar(fit);
        if (!(varpar = malloc(nvp * sizeof *varpar)))
            rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
        else if (stats_lmm_varpar(fit, varpar) != STATS_LMM_OK)
            rc = fail(err, STATS_CURVE_E_FIT, "point %zu: the fit has no variance parameters", q);
        if (!rc) {
            stats_ddf_model m = {.n = stats_lmm_n(fit), .p = p, .x = stats_lmm_X(fit), .beta = stats_lmm_beta(fit), .vcov = stats_lmm_vcov(fit),
                           .reml = stats_lmm_reml(fit), .sigma2 = stats_lmm_sigma2(fit), .nvarpar = nvp, .varpar = varpar,
                           .devfun_vp = cb_devfun, .vcov_vp = cb_vcov, .ctx = (void *)fit};
            stats_ddf_ttest t;
            if ((s = stats_ddf_satt_alloc(&m, &satt)) || (s = stats_ddf_satt_contrast(satt, l, &t)))
                rc = fail(err, s == STATS_DDF_E_NOMEM ? STATS_CURVE_E_NOMEM : STATS_CURVE_E_FIT, "point %zu (%g %%): Satterthwaite df: %s",
                          q, in->point_pct[q], stats_ddf_strerror(s));
            else {
                pt->estimate = t.estimate;
                pt->se = t.se;
                pt->df = t.df;
                pt->t = t.t;
                pt->p = t.p;
            }
        }
        /* Conditional residuals y - X beta - Z b of the point's rows, and the level statistics. */
        const double *X = stats_lmm_X(fit), *y = stats_lmm_y(fit), *beta = stats_lmm_beta(fit);
        for (size_t r = 0; !rc && r < fr.n; r++) {
            double e = y[r];
            for (size_t j = 0; j < p; j++)
                e -= X[r * p + j] * beta[j];
            for (size_t t = 0; t < stats_lmm_nre(fit); t++) {
                size_t k = stats_lmm_re_k(fit, t), lev = stats_lmm_re_index(fit, t)[r];
                const double *z = stats_lmm_re_Z(fit, t) + r * k;
                for (size_t j = 0; j < k; j++) {
                    double b = 0;
                    if (stats_lmm_ranef(fit, t, lev, j, &b, NULL) == STATS_LMM_OK)
                        e -= z[j] * b;
                }
            }
            w->resid[in->curve[w->rows[w->start[q] + r]] * in->npoints + q] = e;
        }
        if (!rc)
            level_stats(w, q, y, fr.n, pt);
    }
    stats_ddf_satt_free(satt);
    free(varpar);
    free(l);
    stats_lmm_free(fit);
    stats_design_free(d);
    return rc;
}

/* pct of a fractional node position, linear between points. */
static double pct_at(const stats_curve_input *in, double x)
{
    if (x <= 0)
        return in->point_pct[0];
    size_t k = (size_t)floor(x);
    if (k >= in->npoints - 1)
        return in->point_pct[in->npoints - 1];
    double f = x - (double)k;
    return in->point_pct[k] + f * (in->point_pct[k + 1] - in->point_pct[k]);
}

/* Block id of every curve (0..nblocks-1, by first appearance) into bid. */
static size_t block_ids(const work *w, size_t *bid)
{
    const stats_curve_input *in = w->in;
    if (w->bcol == SIZE_MAX) {
        /* No blocks (a model without random effects): every curve is exchangeable. */
        for (size_t k = 0; k < in->ncurves; k++)
            bid[k] = 0;
        return 1;
    }
    const stats_design_column *bc = &in->frame->cols[w->bcol];
    size_t nb = 0;
    size_t *first = malloc(in->ncurves * sizeof *first);
    if (!first)
        return 0;
    for (size_t k = 0; k < in->ncurves; k++) {
        size_t b = 0;
        while (b < nb && !same_value(bc, w->rep[first[b]], w->rep[k]))
            b++;
        if (b == nb)
            first[nb++] = k;
        bid[k] = b;
    }
    free(first);
    return nb;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* What every permutation shares: the curves grouped by block and how to relabel them. */
typedef struct perm_plan {
    const work *w;
    size_t C, nb;
    const size_t *bid, *order, *bstart;
    int within;               /* the factor varies within some block: shuffle inside blocks */
    double *maxima;           /* nperm; [0] the observed labelling */
    double *tcurves;          /* nperm x npoints: each permutation's t curve ([0] observed) */
    struct perm_ws *ws;       /* one per worker of the pool */
} perm_plan;

/* A worker's own frame buffers and labels (the read-only parts of work are shared), and the
 * first error of the permutations it ran (they come to it in increasing order). */
typedef struct perm_ws {
    work w;
    size_t *src, *bperm;
    int rc;
    size_t err_seq;
    stats_curve_error err;
} perm_ws;

/* Permutation it's labelling into source: its own stream (splitmix64 seeded from the seed
 * and it), so the result does not depend on the number of threads. */
static void relabel(const perm_plan *pl, size_t it, size_t *source, size_t *src, size_t *bperm)
{
    uint64_t mix = pl->w->in->seed + (uint64_t)it * 0xD1B54A32D192ED03ull;
    uint64_t state = next_u64(&mix);
    if (pl->within) {
        for (size_t x = 0; x < pl->C; x++)
            src[x] = pl->order[x];
        for (size_t b = 0; b < pl->nb; b++)
            shuffle(src + pl->bstart[b], pl->bstart[b + 1] - pl->bstart[b], &state);
        for (size_t x = 0; x < pl->C; x++)
            source[pl->order[x]] = src[x];
    } else {
        for (size_t b = 0; b < pl->nb; b++)
            bperm[b] = b;
        shuffle(bperm, pl->nb, &state);
        for (size_t k = 0; k < pl->C; k++)
            source[k] = pl->order[pl->bstart[bperm[pl->bid[k]]]];
    }
}

static int perm_ws_open(const perm_plan *pl, perm_ws *ws)
{
    ws->w = *pl->w;
    ws->w.num = NULL;
    ws->w.text = NULL;
    ws->w.cols = NULL;
    ws->w.source = malloc(pl->C * sizeof *ws->w.source);
    ws->src = malloc(pl->C * sizeof *ws->src);
    ws->bperm = malloc(pl->nb * sizeof *ws->bperm);
    return !ws->w.source || !ws->src || !ws->bperm || alloc_buffers(&ws->w) ? -1 : 0;
}

static void perm_ws_close(perm_ws *ws)
{
    free_buffers(&ws->w);
    free(ws->w.source);
    free(ws->src);
    free(ws->bperm);
}

/* The pool's job: permutation seq + 1 (the observed labelling is 0) on worker `worker`. */
static int perm_job(void *arg, size_t seq, size_t worker)
{
    perm_plan *pl = arg;
    perm_ws *ws = &pl->ws[worker];
    const stats_curve_input *in = pl->w->in;
    size_t it = seq + 1;
    relabel(pl, it, ws->w.source, ws->src, ws->bperm);
    stats_curve_error e = {{0}};
    int rc = STATS_CURVE_OK;
    double mx = -INFINITY;
    for (size_t q = 0; !rc && q < in->npoints; q++) {
        stats_curve_point pt;
        memset(&pt, 0, sizeof pt);
        rc = fit_point(&ws->w, q, 0, &pt, &e);
        mx = fmax(mx, in->two_tailed ? fabs(pt.t) : pt.t);
        pl->tcurves[it * in->npoints + q] = pt.t;
    }
    pl->maxima[it] = mx;
    if (rc && !ws->rc) {
        ws->rc = rc;
        ws->err_seq = seq;
        ws->err = e;
    }
    return rc;
}

/* The largest cluster extent (points) of t above u (and below -u when two-tailed); 0 when
 * none. */
static int max_extent(const double *t, size_t Q, double u, int two_tailed, double *ext)
{
    size_t n = 0;
    if (stats_rft1d_clusters(t, Q, u, two_tailed, NULL, 0, &n))
        return -1;
    *ext = 0;
    if (n == 0)
        return 0;
    stats_rft1d_cluster *c = malloc(n * sizeof *c);
    if (!c || stats_rft1d_clusters(t, Q, u, two_tailed, c, n, &n)) {
        free(c);
        return -1;
    }
    for (size_t k = 0; k < n; k++)
        *ext = fmax(*ext, c[k].extent);
    free(c);
    return 0;
}

/* Clusters of the observed t curve above the permutation threshold, each with the share of
 * permutations (the observed one included) whose largest cluster at that threshold is at
 * least as wide: the cluster-extent permutation p (Nichols & Holmes 2002; spm1d's
 * nonparametric cluster inference with the extent metric). */
static int perm_clusters(const stats_curve_input *in, stats_curve_result *res, const double *tcurves, stats_curve_error *err)
{
    size_t Q = in->npoints, nperm = res->nperm, n = 0;
    double u = res->threshold_perm, *maxext = malloc(nperm * sizeof *maxext);
    stats_rft1d_cluster *c = NULL;
    int rc = maxext ? STATS_CURVE_OK : fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    for (size_t it = 0; !rc && it < nperm; it++)
        if (max_extent(tcurves + it * Q, Q, u, in->two_tailed, &maxext[it]))
            rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    if (!rc && (stats_rft1d_clusters(tcurves, Q, u, in->two_tailed, NULL, 0, &n) ||
                !(c = calloc(n ? n : 1, sizeof *c)) || !(res->clusters_perm = calloc(n ? n : 1, sizeof *res->clusters_perm)) ||
                stats_rft1d_clusters(tcurves, Q, u, in->two_tailed, c, n, &n)))
        rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    double span = (in->point_pct[Q - 1] - in->point_pct[0]) / (double)(Q - 1);
    for (size_t k = 0; !rc && k < n; k++) {
        size_t ge = 0;
        for (size_t it = 0; it < nperm; it++)
            ge += maxext[it] >= c[k].extent;
        res->clusters_perm[k] = (stats_curve_cluster){.start_pct = pct_at(in, c[k].start), .end_pct = pct_at(in, c[k].end),
                                                .extent_pct = c[k].extent * span, .extent_resels = NAN,
                                                .height = c[k].height, .p = (double)ge / (double)nperm,
                                                .sign = c[k].sign};
    }
    res->nclusters_perm = rc ? 0 : n;
    free(c);
    free(maxext);
    return rc;
}

static int permutations(work *w, stats_curve_result *res, stats_curve_error *err)
{
    const stats_curve_input *in = w->in;
    size_t C = in->ncurves, nperm = in->nperm;
    size_t *bid = malloc(C * sizeof *bid), *order = malloc(C * sizeof *order), *bstart = NULL;
    double *maxima = malloc(nperm * sizeof *maxima), *tcurves = malloc(nperm * in->npoints * sizeof *tcurves);
    int rc = STATS_CURVE_OK;
    if (!bid || !order || !maxima || !tcurves)
        rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    size_t nb = rc ? 0 : block_ids(w, bid);
    if (!rc && nb == 0)
        rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    if (!rc && !(bstart = calloc(nb + 1, sizeof *bstart)))
        rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    int within = 0;
    if (!rc) {
        /* order: curves grouped by block; does the factor vary inside any block? */
        for (size_t k = 0; k < C; k++)
            bstart[bid[k] + 1]++;
        for (size_t b = 0; b < nb; b++)
            bstart[b + 1] += bstart[b];
        size_t *fill = calloc(nb, sizeof *fill);
        if (!fill)
            rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
        for (size_t k = 0; !rc && k < C; k++)
            order[bstart[bid[k]] + fill[bid[k]]++] = k;
        free(fill);
        const stats_design_column *fc = &in->frame->cols[w->fcol];
        for (size_t b = 0; !rc && b < nb; b++)
            for (size_t x = bstart[b] + 1; x < bstart[b + 1]; x++)
                within |= !same_value(fc, w->rep[order[x]], w->rep[order[bstart[b]]]);
    }
    if (!rc) {
        /* The observed labelling is the first of the nperm. */
        double obs = -INFINITY;
        for (size_t q = 0; q < in->npoints; q++)
            obs = fmax(obs, in->two_tailed ? fabs(res->points[q].t) : res->points[q].t);
        maxima[0] = obs;
        for (size_t q = 0; q < in->npoints; q++)
            tcurves[q] = res->points[q].t;
        perm_plan pl = {.w = w, .C = C, .nb = nb, .bid = bid, .order = order, .bstart = bstart, .within = within,
                        .maxima = maxima, .tcurves = tcurves};
        size_t jobs = in->jobs ? in->jobs : 1;
        if (jobs > nperm)
            jobs = nperm;
        pool *workers = NULL;
        int prc = pool_open(jobs, 0, 0, &workers);
        size_t nws = prc ? 0 : pool_threads(workers);
        pl.ws = prc ? NULL : calloc(nws, sizeof *pl.ws);
        if (!pl.ws)
            rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
        for (size_t k = 0; !rc && k < nws; k++)
            if (perm_ws_open(&pl, &pl.ws[k]))
                rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
        size_t failed = 0;
        if (!rc && (rc = pool_for(workers, nperm - 1, perm_job, &pl, &failed)))
            for (size_t k = 0; k < nws; k++)
                if (pl.ws[k].rc && pl.ws[k].err_seq == failed && err)
                    *err = pl.ws[k].err;
        pool_close(workers);
        for (size_t k = 0; pl.ws && k < nws; k++)
            perm_ws_close(&pl.ws[k]);
        free(pl.ws);
    }
    if (!rc) {
        qsort(maxima, nperm, sizeof *maxima, cmp_double);
        size_t at = (size_t)ceil((1 - in->alpha) * (double)nperm);
        res->threshold_perm = maxima[at ? (at > nperm ? nperm : at) - 1 : 0];
        res->nperm = nperm;
        rc = perm_clusters(in, res, tcurves, err);
    }
    free(tcurves);
    free(bid);
    free(order);
    free(bstart);
    free(maxima);
    return rc;
}

void stats_curve_result_free(stats_curve_result *r)
{
    if (!r)
        return;
    free(r->points);
    free(r->clusters);
    free(r->clusters_perm);
    free(r);
}

int stats_curve_run(const stats_curve_input *in, stats_curve_result **out, stats_curve_error *err)
{
    if (err)
        err->msg[0] = '\0';
    if (!out)
        return fail(err, STATS_CURVE_E_ARG, "no result pointer");
    *out = NULL;
    if (!in || !in->formula || !in->frame || !in->point || !in->curve || !in->point_pct || !in->factor ||
        !in->level_a || !in->level_b)
        return fail(err, STATS_CURVE_E_ARG, "NULL argument");
    if (in->npoints < 2 || in->ncurves == 0)
        return fail(err, STATS_CURVE_E_ARG, "a curve analysis needs at least 2 points and one curve");
    if (!(in->alpha > 0 && in->alpha < 1))
        return fail(err, STATS_CURVE_E_ARG, "alpha %g is not between 0 and 1", in->alpha);
    if (strcmp(in->level_a, in->level_b) == 0)
        return fail(err, STATS_CURVE_E_FACTOR, "the contrast compares level %s with itself", in->level_a);
    work w;
    memset(&w, 0, sizeof w);
    stats_curve_result *res = calloc(1, sizeof *res);
    int rc = res ? work_init(&w, in, err) : fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    if (!rc) {
        res->npoints = in->npoints;
        res->threshold_perm = NAN;
        if (!(res->points = calloc(in->npoints, sizeof *res->points)))
            rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    }
    for (size_t q = 0; !rc && q < in->npoints; q++)
        rc = fit_point(&w, q, 1, &res->points[q], err);
    /* Smoothness from the curves present at every point. */
    double *R = NULL;
    if (!rc && !(R = malloc(in->ncurves * in->npoints * sizeof *R)))
        rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    size_t nc = 0;
    for (size_t k = 0; !rc && k < in->ncurves; k++) {
        int complete = 1;
        for (size_t q = 0; q < in->npoints; q++)
            complete &= !isnan(w.resid[k * in->npoints + q]);
        if (complete)
            memcpy(R + nc++ * in->npoints, w.resid + k * in->npoints, in->npoints * sizeof *R);
    }
    if (!rc && (nc == 0 || stats_rft1d_fwhm(R, nc, in->npoints, &res->fwhm)))
        rc = fail(err, STATS_CURVE_E_SMOOTHNESS, "%s", nc ? "the residual curves are flat: smoothness undefined"
                                                  : "no curve has rows at every point: smoothness undefined");
    free(R);
    stats_rft1d_field field = {0};
    if (!rc) {
        res->ncurves_fwhm = nc;
        res->fwhm_pct = res->fwhm * (in->point_pct[in->npoints - 1] - in->point_pct[0]) / (double)(in->npoints - 1);
        res->df_rft = INFINITY;
        for (size_t q = 0; q < in->npoints; q++)
            res->df_rft = fmin(res->df_rft, res->points[q].df);
        field = (stats_rft1d_field){.nodes = in->npoints, .fwhm = res->fwhm, .df = res->df_rft, .bonferroni = 1};
        if (stats_rft1d_isf(&field, in->two_tailed ? in->alpha / 2 : in->alpha, &res->threshold_rft))
            rc = fail(err, STATS_CURVE_E_SMOOTHNESS, "no RFT threshold for FWHM %g and df %g", res->fwhm, res->df_rft);
    }
    double *t = NULL;
    if (!rc && !(t = malloc(in->npoints * sizeof *t)))
        rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    size_t ncl = 0;
    stats_rft1d_cluster *cl = NULL;
    if (!rc) {
        for (size_t q = 0; q < in->npoints; q++)
            t[q] = res->points[q].t;
        if (stats_rft1d_clusters(t, in->npoints, res->threshold_rft, in->two_tailed, NULL, 0, &ncl) ||
            !(cl = calloc(ncl ? ncl : 1, sizeof *cl)) ||
            !(res->clusters = calloc(ncl ? ncl : 1, sizeof *res->clusters)) ||
            stats_rft1d_clusters(t, in->npoints, res->threshold_rft, in->two_tailed, cl, ncl, &ncl))
            rc = fail(err, STATS_CURVE_E_NOMEM, "out of memory");
    }
    for (size_t c = 0; !rc && c < ncl; c++) {
        double p;
        double k = cl[c].extent / res->fwhm;
        if (stats_rft1d_p_cluster(&field, k, cl[c].height, &p))
            rc = fail(err, STATS_CURVE_E_SMOOTHNESS, "cluster p undefined");
        else {
            if (in->two_tailed)
                p = fmin(1, 2 * p);
            double s = pct_at(in, cl[c].start), e = pct_at(in, cl[c].end);
            res->clusters[c] = (stats_curve_cluster){.start_pct = s, .end_pct = e,
                                               .extent_pct = cl[c].extent * (in->point_pct[in->npoints - 1] - in->point_pct[0]) /
                                                             (double)(in->npoints - 1),
                                               .extent_resels = k, .height = cl[c].height, .p = p, .sign = cl[c].sign};
        }
    }
    res->nclusters = rc ? 0 : ncl;
    free(cl);
    free(t);
    if (!rc && in->nperm)
        rc = permutations(&w, res, err);
    work_free(&w);
    if (rc) {
        stats_curve_result_free(res);
        return rc;
    }
    *out = res;
    return STATS_CURVE_OK;
}
