/* fit.c - the statistics stage: a SQL view -> formula columns -> design -> lmm fit -> df,
 * Type III tests, emmeans and pairwise contrasts -> the fit tables (MODEL.md section 9;
 * schema/004_stats.sql; fit.h is the contract).
 *
 * The leaves do the science (stats/formula, design, lmm, lm, infer, lmmstat); this file only
 * moves data: it checks names against the schema before quoting them into the one SELECT it
 * builds, reads the rows into plain columns, and writes every result with the statements of
 * sql/queries/fit_store.sql and fit_store_summaries.sql in one transaction.  t tests, Type III
 * F tests, emmeans with pairwise contrasts and emtrends come from stats/infer (over ddf and
 * contrast), with the df of the chosen method (Satterthwaite, Kenward-Roger, containment, or
 * a linear model's residual df). */
#include "fit/fit.h"
#include "stats/contrast.h"
#include "stats/infer.h"
#include "stats/lm.h"
#include "stats/lmmstat.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/hash.h"
#include "base/str.h"
#include "stats/ddf.h"
#include "stats/design.h"
#include "stats/formula.h"
#include "base/strpool.h"
#include "base/version.h"
#include "fit/fit_view.h"
#include "stats/bigmem.h"

/* The optimizer the stored rows name (lmm.h: projected Levenberg-Marquardt Newton). */
#define FIT_OPTIMIZER_NAME "pitchlab-lmm projected LM-Newton"
/* ... and for a linear model (stats/lm.h). */
#define FIT_LM_METHOD_NAME "least squares (Cholesky)"
/* Confidence level of every interval (emmeans' default). */
#define FIT_CONF_LEVEL 0.95

static const char *const ddf_names[FIT_DDF_COUNT] = {"satterthwaite", "kenward-roger", "containment"};

const char *fit_ddf_name(fit_ddf_method m) { return (unsigned)m < FIT_DDF_COUNT ? ddf_names[m] : NULL; }

int fit_ddf_parse(const char *s, fit_ddf_method *m)
{
    for (int i = 0; s && i < FIT_DDF_COUNT; i++)
        if (strcmp(s, ddf_names[i]) == 0) {
            *m = (fit_ddf_method)i;
            return 0;
        }
    return -1;
}

void fit_options_default(fit_options *o)
{
    memset(o, 0, sizeof *o);
    o->reml = 1;
    o->ddf = FIT_DDF_SATTERTHWAITE;
    o->conf_level = 0.95;
}

static void free_pairwise(fit_pairwise *pw, size_t n)
{
    for (size_t i = 0; pw && i < n; i++) {
        free(pw[i].factor);
        for (size_t l = 0; pw[i].emmeans && l < pw[i].nlevels; l++)
            free(pw[i].emmeans[l].level);
        for (size_t c = 0; pw[i].contrasts && c < pw[i].ncontrasts; c++)
            free(pw[i].contrasts[c].contrast);
        free(pw[i].emmeans);
        free(pw[i].contrasts);
    }
    free(pw);
}

void fit_result_free(fit_result *r)
{
    if (!r)
        return;
    free(r->kind);
    free(r->view);
    free(r->formula);
    free(r->label);
    free(r->options_json);
    free(r->optimizer_message);
    for (size_t i = 0; r->varcomp && i < r->nvarcomp; i++) {
        free(r->varcomp[i].grp);
        free(r->varcomp[i].var1);
        free(r->varcomp[i].var2);
    }
    free(r->varcomp);
    for (size_t i = 0; r->groups && i < r->ngroups; i++)
        free(r->groups[i].factor);
    free(r->groups);
    for (size_t k = 0; k < r->ninference && k < 2; k++) {
        fit_inference *in = &r->inference[k];
        for (size_t j = 0; in->coef && j < r->p; j++)
            free(in->coef[j].term);
        for (size_t j = 0; in->anova && j < r->nanova; j++)
            free(in->anova[j].term);
        free(in->coef);
        free(in->anova);
        free_pairwise(in->pairwise, r->npairwise);
    }
    for (size_t i = 0; r->ranef && i < r->nranef; i++) {
        free(r->ranef[i].grp);
        free(r->ranef[i].term);
        free(r->ranef[i].level);
    }
    free(r->ranef);
    for (size_t i = 0; r->trends && i < r->ntrends; i++) {
        free(r->trends[i].factor);
        free(r->trends[i].level);
    }
    free(r->trends);
    free(r->trend_var);
    free(r->weights);
    free(r->obs_y);
    free(r->obs_fitted);
    free(r->obs_fixed);
    for (size_t i = 0; r->icc && i < r->nicc; i++)
        free(r->icc[i].group);
    free(r->icc);
    for (size_t i = 0; r->confint && i < r->nconfint; i++)
        free(r->confint[i].term);
    free(r->confint);
    free(r->equal_slopes.term);
    free(r->compare_factor);
    for (size_t i = 0; r->level_stats && i < r->nlevel_stats; i++)
        free(r->level_stats[i].level);
    free(r->level_stats);
    free(r);
}

/* ---- reading the data ------------------------------------------------------------------ */

/* The columns as read (fit/fit_fit_view.h: text cells pooled, one copy per distinct value), and
 * per column the level order asked for it (apply_orders), or none. */
typedef struct col_order {
    char **levels;
    size_t nlevels;
} col_order;

typedef struct frame_data {
    fit_view_rows rows;
    col_order *order;   /* rows.ncol entries */
} frame_data;

static void frame_free(frame_data *fd)
{
    for (size_t c = 0; fd->order && c < fd->rows.ncol; c++) {
        for (size_t l = 0; fd->order[c].levels && l < fd->order[c].nlevels; l++)
            free(fd->order[c].levels[l]);
        free(fd->order[c].levels);
    }
    free(fd->order);
    fit_view_rows_free(&fd->rows);
    memset(fd, 0, sizeof *fd);
}

static int add_expr_names(fit_view_rows *vr, const stats_formula_expr *e)
{
    if (!e)
        return 0;
    if (e->kind == STATS_FORMULA_EX_COLUMN && fit_view_rows_add(vr, e->column))
        return -1;
    return add_expr_names(vr, e->a) || add_expr_names(vr, e->b) ? -1 : 0;
}

/* The distinct columns formula f names: outcome first, then variables, then grouping columns. */
static int formula_columns(const stats_formula *f, const char *extra, frame_data *fd, pl_err *err)
{
    fit_view_rows *vr = &fd->rows;
    int bad = fit_view_rows_add(vr, f->response);
    for (size_t v = 0; !bad && v < f->nvars; v++)
        bad = f->vars[v].kind == STATS_FORMULA_VAR_EXPR ? add_expr_names(vr, f->vars[v].expr)
                                                   : fit_view_rows_add(vr, f->vars[v].column) ||
                                                         (f->vars[v].group && fit_view_rows_add(vr, f->vars[v].group));
    for (size_t r = 0; !bad && r < f->nranef; r++)
        for (size_t g = 0; !bad && g < f->ranef[r].ngroup; g++)
            bad = fit_view_rows_add(vr, f->ranef[r].group[g]);
    if (!bad && extra)
        bad = fit_view_rows_add(vr, extra);
    if (!bad && !(fd->order = calloc(vr->ncol ? vr->ncol : 1, sizeof *fd->order)))
        bad = 1;
    return bad ? pl_fail(err, PL_ENOMEM, "out of memory") : PL_OK;
}

/* The sorted distinct labels of a column, as design.c orders them (bytes, or numbers). */
static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }
static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int column_levels(const fit_view_col *cd, size_t n, char ***out, size_t *nout)
{
    *out = NULL;
    *nout = 0;
    char **lab = malloc((n ? n : 1) * sizeof *lab);
    if (!lab)
        return -1;
    size_t nu = 0;
    if (cd->is_text) {
        /* The pool holds each distinct value once (and only values of the rows read). */
        size_t m = strpool_count(cd->pool);
        const char **tmp = malloc((m ? m : 1) * sizeof *tmp);
        if (!tmp) {
            free(lab);
            return -1;
        }
        for (size_t i = 0; i < m; i++)
            tmp[i] = strpool_at(cd->pool, i);
        qsort(tmp, m, sizeof *tmp, cmp_str);
        for (size_t i = 0; i < m; i++)
            lab[nu++] = str_dup(tmp[i]);
        free((void *)tmp);
    } else {
        double *tmp = malloc((n ? n : 1) * sizeof *tmp);
        if (!tmp) {
            free(lab);
            return -1;
        }
        memcpy(tmp, cd->num, n * sizeof *tmp);
        qsort(tmp, n, sizeof *tmp, cmp_dbl);
        for (size_t i = 0; i < n; i++)
            if (i == 0 || tmp[i] != tmp[i - 1]) {
                char buf[40];
                stats_formula_format_number(tmp[i], buf, sizeof buf);
                lab[nu++] = str_dup(buf);
            }
        free(tmp);
    }
    int bad = 0;
    for (size_t i = 0; i < nu; i++)
        bad |= !lab[i];
    if (bad) {
        for (size_t i = 0; i < nu; i++)
            free(lab[i]);
        free(lab);
        return -1;
    }
    *out = lab;
    *nout = nu;
    return 0;
}

/* Applies o's level orders: given levels first, the others in sort order. */
static int apply_orders(frame_data *fd, const stats_formula *f, const fit_options *o, pl_err *err)
{
    for (size_t k = 0; k < o->norders; k++) {
        const fit_level_order *lo = &o->orders[k];
        if (!lo->column || (lo->nlevels && !lo->levels))
            return pl_fail(err, PL_EUSAGE, "level order %zu has no column or no levels", k + 1);
        char name[256];
        snprintf(name, sizeof name, "%s", lo->column);
        size_t len = strlen(name);
        if (strncmp(name, "factor(", 7) == 0 && len > 8 && name[len - 1] == ')') {
            name[len - 1] = '\0';
            memmove(name, name + 7, len - 7);
        }
        size_t at_col = fit_view_rows_find(&fd->rows, name);
        fit_view_col *cd = at_col < fd->rows.ncol ? &fd->rows.col[at_col] : NULL;
        int factor_var = 0;
        for (size_t v = 0; v < f->nvars; v++)
            factor_var |= f->vars[v].kind == STATS_FORMULA_VAR_FACTOR && strcmp(f->vars[v].column, name) == 0;
        if (!cd)
            return pl_fail(err, PL_EUSAGE, "level order for %s: the formula names no such column", lo->column);
        if (!cd->is_text && !factor_var) {
            int grouping = 0;
            for (size_t r = 0; r < f->nranef; r++)
                for (size_t g = 0; g < f->ranef[r].ngroup; g++)
                    grouping |= strcmp(f->ranef[r].group[g], name) == 0;
            if (!grouping)
                return pl_fail(err, PL_EUSAGE, "level order for %s: the column is numeric; write factor(%s) in the formula",
                               lo->column, name);
        }
        col_order *co = &fd->order[at_col];
        if (co->levels)
            return pl_fail(err, PL_EUSAGE, "two level orders for column %s", name);
        char **sorted;
        size_t nu;
        if (column_levels(cd, fd->rows.n, &sorted, &nu))
            return pl_fail(err, PL_ENOMEM, "out of memory");
        char **order = calloc(nu ? nu : 1, sizeof *order);
        if (!order) {
            for (size_t i = 0; i < nu; i++)
                free(sorted[i]);
            free(sorted);
            return pl_fail(err, PL_ENOMEM, "out of memory");
        }
        size_t at = 0;
        int rc = PL_OK;
        for (size_t l = 0; !rc && l < lo->nlevels; l++) {
            size_t i = 0;
            while (i < nu && !(sorted[i] && lo->levels[l] && strcmp(sorted[i], lo->levels[l]) == 0))
                i++;
            if (i == nu)
                rc = pl_fail(err, PL_EUSAGE, "level order for %s: level \"%s\" does not occur in the rows used (or is listed twice)",
                             name, lo->levels[l] ? lo->levels[l] : "(null)");
            else {
                order[at++] = sorted[i];
                sorted[i] = NULL;
            }
        }
        for (size_t i = 0; i < nu; i++)
            if (sorted[i]) {
                if (rc)
                    free(sorted[i]);
                else
                    order[at++] = sorted[i];
            }
        free(sorted);
        if (rc) {
            for (size_t i = 0; i < at; i++)
                free(order[i]);
            free(order);
            return rc;
        }
        co->levels = order;
        co->nlevels = nu;
    }
    return PL_OK;
}

/* The hash of a text column: its cells, each with its terminating NUL, one after another
 * (lengths taken once per run of equal pooled pointers); -1 when out of memory. */
static int text_hash(const fit_view_col *cd, size_t n, uint64_t h[2])
{
    size_t total = 0, len = 0;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || cd->text[i] != cd->text[i - 1])
            len = strlen(cd->text[i]) + 1;
        total += len;
    }
    char *buf = stats_bigmem_alloc(total), *at = buf;
    if (!buf)
        return -1;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || cd->text[i] != cd->text[i - 1])
            len = strlen(cd->text[i]) + 1;
        memcpy(at, cd->text[i], len);
        at += len;
    }
    hash128(buf, total, h);
    free(buf);
    return 0;
}

static int data_hash(const frame_data *fd, char hex[33])
{
    /* Two lanes per column, combined in a second pass, so no copy of the whole frame is needed. */
    sbuf b;
    sbuf_init(&b);
    int bad = 0;
    for (size_t c = 0; c < fd->rows.ncol; c++) {
        const fit_view_col *cd = &fd->rows.col[c];
        uint64_t h[2] = {0, 0};
        if (cd->is_text)
            bad |= text_hash(cd, fd->rows.n, h);
        else
            hash128(cd->num, fd->rows.n * sizeof *cd->num, h);
        sbuf_add(&b, cd->name, strlen(cd->name) + 1);
        sbuf_add(&b, (const char *)h, sizeof h);
    }
    bad |= sbuf_failed(&b);
    hash128_hex(sbuf_str(&b), b.len, hex);
    sbuf_free(&b);
    return bad ? -1 : 0;
}

/* ---- leaf errors -> pl codes ------------------------------------------------------------ */

static int design_code(int s)
{
    switch (s) {
    case STATS_DESIGN_E_NOMEM: return PL_ENOMEM;
    case STATS_DESIGN_E_NO_COLUMN: return PL_ENOTFOUND;
    case STATS_DESIGN_E_TOO_LARGE: return PL_EUNSUPPORTED;
    default: return PL_EDATA;
    }
}

static int lmm_code(int s)
{
    switch (s) {
    case STATS_LMM_E_NOMEM: return PL_ENOMEM;
    case STATS_LMM_E_PARSE: return PL_EUSAGE;
    case STATS_LMM_E_UNSUPPORTED: case STATS_LMM_E_NO_RANEF: return PL_EUNSUPPORTED;
    case STATS_LMM_E_NO_COLUMN: return PL_ENOTFOUND;
    default: return PL_EDATA;
    }
}

/* Every stats_infer_method is a fit_ddf_method of the same number. */
static stats_infer_method infer_of(fit_ddf_method m)
{
    switch (m) {
    case FIT_DDF_KENWARD_ROGER: return STATS_INFER_KENWARD_ROGER;
    case FIT_DDF_CONTAINMENT: return STATS_INFER_CONTAINMENT;
    default: return STATS_INFER_SATTERTHWAITE;
    }
}

static int infer_code(int s)
{
    switch (s) {
    case STATS_INFER_E_NOMEM: return PL_ENOMEM;
    case STATS_INFER_E_UNSUPPORTED: return PL_EUNSUPPORTED;
    case STATS_INFER_E_USAGE: return PL_EUSAGE;
    case STATS_INFER_E_NOTFOUND: return PL_ENOTFOUND;
    default: return PL_EDATA;
    }
}

static int infer_fail(int s, const stats_infer_error *ie, pl_err *err) { return pl_fail(err, infer_code(s), "%s", ie->msg); }

/* emmeans and pairwise contrasts of one factor (stats/infer) into the result's rows. */
static int fill_pairwise(const stats_infer *ic, fit_ddf_method method, const fit_options *o, const char *factor,
                         stats_contrast_adjust adjust, fit_pairwise *pw, pl_err *err)
{
    stats_contrast_set *cs = NULL;
    stats_infer_error ie;
    int s = stats_infer_emmeans(ic, infer_of(method), factor, o->at, o->nat, FIT_CONF_LEVEL, adjust, &cs, &ie);
    if (s)
        return infer_fail(s, &ie, err);
    size_t nl = stats_contrast_nlevels(cs);
    pw->factor = str_dup(factor);
    pw->adjust = adjust;
    pw->nlevels = nl;
    pw->emmeans = calloc(nl, sizeof *pw->emmeans);
    pw->ncontrasts = stats_contrast_npairs(cs);
    pw->contrasts = calloc(pw->ncontrasts, sizeof *pw->contrasts);
    int rc = PL_OK;
    if (!pw->factor || !pw->emmeans || !pw->contrasts)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t i = 0; !rc && i < nl; i++) {
        const stats_contrast_row *t = stats_contrast_emmean(cs, i);
        fit_emmean *e = &pw->emmeans[i];
        *e = (fit_emmean){.level = str_dup(t->label), .emmean = t->estimate, .std_error = t->se, .df = t->df,
                          .lower_cl = t->lower, .upper_cl = t->upper, .t_value = t->t, .p_value = t->p};
        if (!e->level)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    for (size_t c = 0; !rc && c < pw->ncontrasts; c++) {
        const stats_contrast_row *t = stats_contrast_pair(cs, c), *tk = stats_contrast_pair_tukey(cs, c), *ad = stats_contrast_pair_adjusted(cs, c);
        fit_contrast *ct = &pw->contrasts[c];
        *ct = (fit_contrast){.contrast = str_dup(t->label), .estimate = t->estimate, .std_error = t->se, .df = t->df,
                             .t_value = t->t, .p_value = t->p, .lower_cl = t->lower, .upper_cl = t->upper,
                             .p_tukey = tk->p, .lower_cl_tukey = tk->lower, .upper_cl_tukey = tk->upper,
                             .p_adjusted = ad->p, .lower_cl_adjusted = ad->lower, .upper_cl_adjusted = ad->upper};
        if (!ct->contrast)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    stats_contrast_set_free(cs);
    return rc;
}

/* One method's t tests, Type III rows and emmeans (stats/infer) into the result's rows. */
static int fill_inference(const stats_infer *ic, const stats_design *d, fit_ddf_method method, const fit_options *o,
                          fit_result *r, const char *const *factors, pl_err *err)
{
    fit_inference *in = &r->inference[r->ninference++];
    in->method = method;
    in->coef = calloc(r->p ? r->p : 1, sizeof *in->coef);
    in->anova = calloc(r->nanova ? r->nanova : 1, sizeof *in->anova);
    in->pairwise = calloc(r->npairwise ? r->npairwise : 1, sizeof *in->pairwise);
    int rc = PL_OK, s;
    stats_infer_error ie;
    if (!in->coef || !in->anova || !in->pairwise)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t j = 0; !rc && j < r->p; j++) {
        stats_ddf_ttest t;
        if ((s = stats_infer_coef(ic, infer_of(method), j, &t, &ie))) {
            rc = infer_fail(s, &ie, err);
            break;
        }
        in->coef[j] = (fit_coef){.term = str_dup(stats_design_colname(d, j)), .estimate = t.estimate,
                                 .std_error = t.se, .df = t.df, .t_value = t.t, .p_value = t.p};
        if (!in->coef[j].term)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    for (size_t t = 0; !rc && t < r->nanova; t++) {
        stats_ddf_ftest row;
        if ((s = stats_infer_anova(ic, infer_of(method), t, &row, &ie))) {
            rc = infer_fail(s, &ie, err);
            break;
        }
        in->anova[t] = (fit_ftest){.term = str_dup(stats_infer_term_label(ic, t)), .sum_sq = row.sum_sq,
                                   .mean_sq = row.mean_sq, .num_df = row.num_df, .den_df = row.den_df,
                                   .f_value = row.f_value, .p_value = row.p_value};
        if (!in->anova[t].term)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    for (size_t k = 0; !rc && k < r->npairwise; k++)
        rc = fill_pairwise(ic, method, o, factors[k], r->adjust, &in->pairwise[k], err);
    return rc;
}

/* ---- compare: descriptive statistics per level --------------------------------------- */

typedef struct lab_row {
    const char *group;
    double y;
} lab_row;

static int cmp_lab_row(const void *a, const void *b)
{
    return strcmp(((const lab_row *)a)->group, ((const lab_row *)b)->group);
}

static int level_stats(const frame_data *fd, const stats_design *d, const char *outcome, const char *by,
                       const char *group, fit_result *r, pl_err *err)
{
    const fit_view_col *cy = NULL, *cb = NULL, *cg = NULL;
    for (size_t c = 0; c < fd->rows.ncol; c++) {
        if (!strcmp(fd->rows.col[c].name, outcome)) cy = &fd->rows.col[c];
        if (!strcmp(fd->rows.col[c].name, by)) cb = &fd->rows.col[c];
        if (!strcmp(fd->rows.col[c].name, group)) cg = &fd->rows.col[c];
    }
    size_t nl = 0;
    if (!cy || !cb || !cg || stats_design_ref_grid_size(d, by, &nl) != STATS_DESIGN_OK)
        return pl_fail(err, PL_EDATA, "compare: %s is not a categorical column of the model", by);
    r->level_stats = calloc(nl, sizeof *r->level_stats);
    lab_row *rows = malloc((fd->rows.n ? fd->rows.n : 1) * sizeof *rows);
    char **bylab = calloc(fd->rows.n ? fd->rows.n : 1, sizeof *bylab), **glab = calloc(fd->rows.n ? fd->rows.n : 1, sizeof *glab);
    int rc = PL_OK;
    if (!r->level_stats || !rows || !bylab || !glab)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    r->nlevel_stats = nl;
    /* Labels exactly as the design writes them, so rows match the model's levels. */
    for (size_t i = 0; !rc && i < fd->rows.n; i++) {
        char buf[40];
        if (!cb->is_text)
            stats_formula_format_number(cb->num[i], buf, sizeof buf);
        bylab[i] = str_dup(cb->is_text ? cb->text[i] : buf);
        if (!cg->is_text)
            stats_formula_format_number(cg->num[i], buf, sizeof buf);
        glab[i] = str_dup(cg->is_text ? cg->text[i] : buf);
        if (!bylab[i] || !glab[i])
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    for (size_t k = 0; !rc && k < nl; k++) {
        const char *lev = stats_design_factor_level(d, by, k);
        size_t m = 0;
        double sum = 0;
        for (size_t i = 0; i < fd->rows.n; i++)
            if (strcmp(bylab[i], lev) == 0) {
                rows[m++] = (lab_row){glab[i], cy->num[i]};
                sum += cy->num[i];
            }
        double mean = m ? sum / (double)m : NAN, ss = 0;
        for (size_t i = 0; i < m; i++)
            ss += (rows[i].y - mean) * (rows[i].y - mean);
        qsort(rows, m, sizeof *rows, cmp_lab_row);
        size_t ng = 0;
        for (size_t i = 0; i < m; i++)
            ng += i == 0 || strcmp(rows[i].group, rows[i - 1].group) != 0;
        r->level_stats[k] = (fit_level_stat){.level = str_dup(lev), .n_groups = ng, .n_obs = m, .mean = mean,
                                             .sd = m > 1 ? sqrt(ss / (double)(m - 1)) : NAN};
        if (!r->level_stats[k].level)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < fd->rows.n; i++) {
        if (bylab)
            free(bylab[i]);
        if (glab)
            free(glab[i]);
    }
    free(bylab);
    free(glab);
    free(rows);
    return rc;
}

/* ---- storing ----------------------------------------------------------------------------- */

#define FIT_NSTMT 8

/* Text is bound with db_bind_text (NULL for a missing or empty string: no label, no
 * message, no second variable), except the labels of levels, which come from the data and
 * may be the empty string, a level like any other (their columns are NOT NULL). */
static void bind_level(sqlite3_stmt *st, int i, const char *level)
{
    sqlite3_bind_text(st, i, level, -1, SQLITE_TRANSIENT);
}

static int step(sqlite3 *db, sqlite3_stmt *st, pl_err *err)
{
    int s = sqlite3_step(st);
    int rc = s == SQLITE_DONE ? PL_OK : db_fail(db, "storing the fit", err);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return rc;
}

/* Stores one row of a per-method result table (coefficients, ANOVA, emmeans, contrasts):
 * the fit's id, the inference method, the factor when the table has one (with_factor), the
 * row's index and label (a level keeps "" as text, other labels store it as NULL), then the nv
 * values v, in the statement's parameter order. */
static int store_method_row(sqlite3 *db, sqlite3_stmt *s, long long id, const char *method, int with_factor,
                            const char *factor, size_t idx, const char *label, int label_is_level, const double *v,
                            size_t nv, pl_err *err)
{
    int c = 1;
    sqlite3_bind_int64(s, c++, id);
    db_bind_text(s, c++, method);
    if (with_factor)
        db_bind_text(s, c++, factor);
    sqlite3_bind_int64(s, c++, (sqlite3_int64)idx);
    if (label_is_level)
        bind_level(s, c++, label);
    else
        db_bind_text(s, c++, label);
    for (size_t k = 0; k < nv; k++)
        db_bind_real(s, c++, v[k]);
    return step(db, s, err);
}

/* The statements of sql/queries/fit_store_summaries.sql, in their order. */
#define FIT_NSUMSTMT 5

/* The rows of schema/012 for the stored fit r->id, inside store()'s transaction. */
static int store_summaries(sqlite3 *db, const fit_result *r, pl_err *err)
{
    sqlite3_stmt *st[FIT_NSUMSTMT];
    int rc = db_prepare_script(db, "sql/queries/fit_store_summaries.sql", st, FIT_NSUMSTMT, err);
    sqlite3_stmt *s = st[0];
    if (!rc) {
        sqlite3_bind_int64(s, 1, r->id);
        db_bind_text(s, 2, r->model);
        db_bind_text(s, 3, r->weights);
        db_bind_real(s, 4, r->r2_marginal);
        db_bind_real(s, 5, r->r2_conditional);
        rc = step(db, s, err);
    }
    for (size_t g = 0; !rc && g < r->nicc; g++) {
        s = st[1];
        sqlite3_bind_int64(s, 1, r->id);
        db_bind_text(s, 2, r->icc[g].group);
        db_bind_real(s, 3, r->icc[g].icc);
        rc = step(db, s, err);
    }
    for (size_t i = 0; !rc && i < r->nconfint; i++) {
        s = st[2];
        sqlite3_bind_int64(s, 1, r->id);
        db_bind_text(s, 2, r->confint[i].method);
        sqlite3_bind_int64(s, 3, (sqlite3_int64)i);
        db_bind_text(s, 4, r->confint[i].term);
        db_bind_real(s, 5, r->confint[i].level);
        db_bind_real(s, 6, r->confint[i].lower);
        db_bind_real(s, 7, r->confint[i].upper);
        rc = step(db, s, err);
    }
    for (size_t i = 0; !rc && i < r->nranef; i++) {
        s = st[3];
        sqlite3_bind_int64(s, 1, r->id);
        sqlite3_bind_int64(s, 2, (sqlite3_int64)i);
        db_bind_text(s, 3, r->ranef[i].grp);
        db_bind_text(s, 4, r->ranef[i].term);
        bind_level(s, 5, r->ranef[i].level);
        db_bind_real(s, 6, r->ranef[i].condval);
        db_bind_real(s, 7, r->ranef[i].condsd);
        rc = step(db, s, err);
    }
    for (size_t i = 0; !rc && i < r->nobs; i++) {
        s = st[4];
        sqlite3_bind_int64(s, 1, r->id);
        sqlite3_bind_int64(s, 2, (sqlite3_int64)i);
        db_bind_real(s, 3, r->obs_y[i]);
        db_bind_real(s, 4, r->obs_fitted[i]);
        db_bind_real(s, 5, r->obs_fixed[i]);
        db_bind_real(s, 6, r->obs_y[i] - r->obs_fitted[i]);
        rc = step(db, s, err);
    }
    for (size_t k = 0; k < FIT_NSUMSTMT; k++)
        sqlite3_finalize(st[k]);
    return rc;
}

static int store(sqlite3 *db, fit_result *r, pl_err *err)
{
    sqlite3_stmt *st[FIT_NSTMT];
    int rc = db_prepare_script(db, "sql/queries/fit_store.sql", st, FIT_NSTMT, err);
    if (!rc)
        rc = db_begin(db, err);
    if (rc) {
        for (size_t k = 0; k < FIT_NSTMT; k++)
            sqlite3_finalize(st[k]);
        return rc;
    }
    sqlite3_stmt *s = st[0];
    db_bind_text(s, 1, r->label);
    db_bind_text(s, 2, r->kind);
    db_bind_text(s, 3, r->view);
    db_bind_text(s, 4, r->formula);
    db_bind_text(s, 5, r->options_json);
    db_bind_text(s, 6, r->data_hash);
    sqlite3_bind_int64(s, 7, (sqlite3_int64)r->n_used);
    sqlite3_bind_int64(s, 8, (sqlite3_int64)r->n_dropped);
    sqlite3_bind_int(s, 9, r->reml);
    db_bind_text(s, 10, fit_ddf_name(r->ddf));
    db_bind_real(s, 11, r->sigma);
    db_bind_real(s, 12, r->loglik);
    db_bind_real(s, 13, r->reml ? r->criterion : NAN);
    db_bind_real(s, 14, r->reml ? NAN : r->criterion);
    db_bind_real(s, 15, r->aic);
    db_bind_real(s, 16, r->bic);
    sqlite3_bind_int64(s, 17, (sqlite3_int64)r->loglik_df);
    sqlite3_bind_int(s, 18, r->converged);
    sqlite3_bind_int(s, 19, r->singular);
    db_bind_text(s, 20, r->model && !strcmp(r->model, "lm") ? FIT_LM_METHOD_NAME : FIT_OPTIMIZER_NAME);
    db_bind_text(s, 21, r->optimizer_message);
    sqlite3_bind_int64(s, 22, (sqlite3_int64)r->iterations);
    sqlite3_bind_int64(s, 23, (sqlite3_int64)r->evaluations);
    db_bind_real(s, 24, r->max_grad);
    db_bind_text(s, 25, pitchlab_version());
    db_bind_text(s, 26, r->created_at);
    rc = step(db, s, err);
    if (!rc)
        r->id = (long long)sqlite3_last_insert_rowid(db);
    for (size_t g = 0; !rc && g < r->ngroups; g++) {
        s = st[1];
        sqlite3_bind_int64(s, 1, r->id);
        db_bind_text(s, 2, r->groups[g].factor);
        sqlite3_bind_int64(s, 3, (sqlite3_int64)r->groups[g].nlevels);
        rc = step(db, s, err);
    }
    for (size_t k = 0; !rc && k < r->ninference; k++) {
        const fit_inference *in = &r->inference[k];
        const char *m = fit_ddf_name(in->method);
        for (size_t j = 0; !rc && j < r->p; j++) {
            const fit_coef *c = &in->coef[j];
            const double v[] = {c->estimate, c->std_error, c->df, c->t_value, c->p_value};
            rc = store_method_row(db, st[2], r->id, m, 0, NULL, j, c->term, 0, v, sizeof v / sizeof v[0], err);
        }
        for (size_t j = 0; !rc && j < r->nanova; j++) {
            const fit_ftest *a = &in->anova[j];
            const double v[] = {a->sum_sq, a->mean_sq, a->num_df, a->den_df, a->f_value, a->p_value};
            rc = store_method_row(db, st[4], r->id, m, 0, NULL, j, a->term, 0, v, sizeof v / sizeof v[0], err);
        }
        for (size_t q = 0; !rc && q < r->npairwise; q++) {
            const fit_pairwise *pw = &in->pairwise[q];
            for (size_t i = 0; !rc && i < pw->nlevels; i++) {
                const fit_emmean *e = &pw->emmeans[i];
                const double v[] = {e->emmean, e->std_error, e->df, e->lower_cl, e->upper_cl, e->t_value, e->p_value};
                rc = store_method_row(db, st[5], r->id, m, 1, pw->factor, i, e->level, 1, v, sizeof v / sizeof v[0], err);
            }
            for (size_t i = 0; !rc && i < pw->ncontrasts; i++) {
                const fit_contrast *c = &pw->contrasts[i];
                const double v[] = {c->estimate, c->std_error,  c->df,          c->t_value,       c->p_value,
                                    c->p_tukey,  c->lower_cl,   c->upper_cl,    c->lower_cl_tukey, c->upper_cl_tukey};
                rc = store_method_row(db, st[6], r->id, m, 1, pw->factor, i, c->contrast, 0, v, sizeof v / sizeof v[0],
                                      err);
            }
        }
    }
    for (size_t i = 0; !rc && i < r->nvarcomp; i++) {
        const fit_varcomp *v = &r->varcomp[i];
        s = st[3];
        sqlite3_bind_int64(s, 1, r->id);
        sqlite3_bind_int64(s, 2, (sqlite3_int64)i);
        db_bind_text(s, 3, v->grp);
        db_bind_text(s, 4, v->var1);
        db_bind_text(s, 5, v->var2);
        db_bind_real(s, 6, v->vcov);
        db_bind_real(s, 7, v->sdcor);
        rc = step(db, s, err);
    }
    for (size_t i = 0; !rc && i < r->nlevel_stats; i++) {
        const fit_level_stat *ls = &r->level_stats[i];
        s = st[7];
        sqlite3_bind_int64(s, 1, r->id);
        db_bind_text(s, 2, r->compare_factor);
        sqlite3_bind_int64(s, 3, (sqlite3_int64)i);
        bind_level(s, 4, ls->level);
        sqlite3_bind_int64(s, 5, (sqlite3_int64)ls->n_groups);
        sqlite3_bind_int64(s, 6, (sqlite3_int64)ls->n_obs);
        db_bind_real(s, 7, ls->mean);
        db_bind_real(s, 8, ls->sd);
        rc = step(db, s, err);
    }
    for (size_t k = 0; k < FIT_NSTMT; k++)
        sqlite3_finalize(st[k]);
    if (!rc)
        rc = store_summaries(db, r, err);
    if (!rc)
        rc = db_commit(db, err);
    if (rc) {
        db_rollback(db);
        r->id = 0;
    }
    return rc;
}

/* ---- the stage -------------------------------------------------------------------------- */

static void options_json(const fit_options *o, const stats_lmm_options *lo, sbuf *b)
{
    sbuf_addf(b, "{\"reml\":%s,\"ddf\":", o->reml ? "true" : "false");
    sbuf_add_json_string(b, fit_ddf_name(o->ddf));
    sbuf_adds(b, ",\"levels\":{");
    for (size_t k = 0; k < o->norders; k++) {
        if (k)
            sbuf_adds(b, ",");
        sbuf_add_json_string(b, o->orders[k].column);
        sbuf_adds(b, ":[");
        for (size_t l = 0; l < o->orders[k].nlevels; l++) {
            if (l)
                sbuf_adds(b, ",");
            sbuf_add_json_string(b, o->orders[k].levels[l]);
        }
        sbuf_adds(b, "]");
    }
    sbuf_adds(b, "},\"at\":{");
    for (size_t a = 0; a < o->nat; a++) {
        if (a)
            sbuf_adds(b, ",");
        sbuf_add_json_string(b, o->at[a].name);
        sbuf_adds(b, ":");
        sbuf_add_json_number(b, o->at[a].value);
    }
    sbuf_adds(b, "},\"adjust\":");
    sbuf_add_json_string(b, stats_contrast_adjust_name(o->adjust));
    if (o->weights) {
        sbuf_adds(b, ",\"weights\":");
        sbuf_add_json_string(b, o->weights);
    }
    sbuf_adds(b, ",\"contrasts\":\"treatment\",\"optimizer\":{\"xtol\":");
    sbuf_add_json_number(b, lo->xtol);
    sbuf_adds(b, ",\"gtol\":");
    sbuf_add_json_number(b, lo->gtol);
    sbuf_addf(b, ",\"max_iter\":%zu,\"max_eval\":%zu,\"fd_step\":", lo->max_iter, lo->max_eval);
    sbuf_add_json_number(b, lo->fd_step);
    sbuf_adds(b, ",\"singular_tol\":");
    sbuf_add_json_number(b, lo->singular_tol);
    sbuf_adds(b, "}}");
}

static int fill_fit(fit_result *r, const stats_lmm_fit *fit, pl_err *err)
{
    r->p = stats_lmm_p(fit);
    r->n_used = stats_lmm_n(fit);
    r->sigma = stats_lmm_sigma(fit);
    r->criterion = stats_lmm_criterion(fit);
    r->loglik = stats_lmm_loglik(fit);
    r->loglik_df = stats_lmm_loglik_df(fit);
    r->aic = stats_lmm_aic(fit);
    r->bic = stats_lmm_bic(fit);
    r->singular = stats_lmm_singular(fit) != 0;
    const stats_lmm_convergence *cv = stats_lmm_convergence_info(fit);
    r->converged = cv->converged != 0;
    r->iterations = cv->iterations;
    r->evaluations = cv->evaluations;
    r->max_grad = cv->max_grad;
    r->optimizer_message = str_dup(cv->message ? cv->message : "");
    r->nvarcomp = stats_lmm_nvarcorr(fit);
    r->varcomp = calloc(r->nvarcomp ? r->nvarcomp : 1, sizeof *r->varcomp);
    r->ngroups = stats_lmm_ngroupfactors(fit);
    r->groups = calloc(r->ngroups ? r->ngroups : 1, sizeof *r->groups);
    if (!r->optimizer_message || !r->varcomp || !r->groups)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t i = 0; i < r->nvarcomp; i++) {
        stats_lmm_varcorr_row row;
        if (stats_lmm_varcorr(fit, i, &row) != STATS_LMM_OK)
            return pl_fail(err, PL_EDATA, "variance component %zu missing", i);
        fit_varcomp *v = &r->varcomp[i];
        *v = (fit_varcomp){.grp = str_dup(row.grp), .var1 = str_dup(row.var1), .var2 = str_dup(row.var2),
                           .vcov = row.vcov, .sdcor = row.sdcor};
        if (!v->grp || (row.var1 && !v->var1) || (row.var2 && !v->var2))
            return pl_fail(err, PL_ENOMEM, "out of memory");
    }
    for (size_t g = 0; g < r->ngroups; g++) {
        r->groups[g] = (fit_group){.factor = str_dup(stats_lmm_groupfactor_name(fit, g)),
                                   .nlevels = stats_lmm_groupfactor_nlevels(fit, g)};
        if (!r->groups[g].factor)
            return pl_fail(err, PL_ENOMEM, "out of memory");
    }
    return PL_OK;
}

/* Column j named `name`, or p when there is none. */
static size_t coef_named(const stats_design *d, const char *name)
{
    size_t p = stats_design_p(d), j = 0;
    while (j < p && strcmp(stats_design_colname(d, j), name) != 0)
        j++;
    return j;
}

/* emtrends (stats/infer) at each level of each categorical main effect, or one "overall"
 * row without one. */
static int fill_trends(const stats_infer *ic, const stats_design *d, const fit_options *o, fit_result *r,
                       const char *const *factors, pl_err *err)
{
    size_t nf = r->npairwise, total = 0, nl;
    for (size_t k = 0; k < nf; k++)
        if (stats_design_ref_grid_size(d, factors[k], &nl) == STATS_DESIGN_OK)
            total += nl;
    if (nf == 0)
        total = 1;
    stats_infer_trend_row *rows = malloc(total * sizeof *rows);
    if (!rows || !(r->trend_var = str_dup(o->trend)) || !(r->trends = calloc(total, sizeof *r->trends))) {
        free(rows);
        return pl_fail(err, PL_ENOMEM, "out of memory");
    }
    int rc = PL_OK;
    for (size_t k = 0; !rc && k < (nf ? nf : 1); k++) {
        const char *factor = nf ? factors[k] : NULL;
        stats_infer_error ie;
        int s = stats_infer_trend(ic, o->trend, factor, o->at, o->nat, FIT_CONF_LEVEL, rows, total - r->ntrends, &nl, &ie);
        if (s) {
            rc = infer_fail(s, &ie, err);
            break;
        }
        for (size_t i = 0; !rc && i < nl; i++) {
            const stats_infer_trend_row *w = &rows[i];
            fit_trend *tr = &r->trends[r->ntrends++];
            *tr = (fit_trend){.factor = factor ? str_dup(factor) : NULL,
                              .level = str_dup(factor ? stats_design_factor_level(d, factor, i) : "overall"),
                              .trend = w->estimate, .se = w->se, .df = w->df, .lower = w->lower,
                              .upper = w->upper, .t = w->t, .p = w->p};
            if ((factor && !tr->factor) || !tr->level)
                rc = pl_fail(err, PL_ENOMEM, "out of memory");
        }
    }
    free(rows);
    return rc;
}

/* The result of a linear model: its fit statistics and the residual as the one variance. */
static int fill_fit_lm(fit_result *r, const stats_lm_fit *lm, pl_err *err)
{
    r->p = stats_lm_p(lm);
    r->n_used = stats_design_n(stats_lm_design(lm));
    r->sigma = stats_lm_sigma(lm);
    r->loglik = stats_lm_loglik(lm);
    r->criterion = -2 * r->loglik;
    r->loglik_df = stats_lm_npar(lm);
    r->aic = stats_lm_aic(lm);
    r->bic = stats_lm_bic(lm);
    r->converged = 1;
    r->optimizer_message = str_dup("closed form: weighted least squares");
    r->nvarcomp = 1;
    r->varcomp = calloc(1, sizeof *r->varcomp);
    r->groups = calloc(1, sizeof *r->groups);
    if (!r->optimizer_message || !r->varcomp || !r->groups)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    r->varcomp[0] = (fit_varcomp){.grp = str_dup("Residual"), .vcov = r->sigma * r->sigma, .sdcor = r->sigma};
    return r->varcomp[0].grp ? PL_OK : pl_fail(err, PL_ENOMEM, "out of memory");
}

/* The conditional modes of every term, coefficient and level (lme4's ranef order). */
static int fill_ranef(fit_result *r, const stats_lmm_fit *fit, pl_err *err)
{
    size_t n = 0;
    for (size_t t = 0; t < stats_lmm_nre(fit); t++)
        n += stats_lmm_re_k(fit, t) * stats_lmm_re_nlevels(fit, t);
    if (!(r->ranef = calloc(n ? n : 1, sizeof *r->ranef)))
        return pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t t = 0; t < stats_lmm_nre(fit); t++)
        for (size_t j = 0; j < stats_lmm_re_k(fit, t); j++)
            for (size_t l = 0; l < stats_lmm_re_nlevels(fit, t); l++) {
                fit_ranef_row *b = &r->ranef[r->nranef++];
                if (stats_lmm_ranef(fit, t, l, j, &b->condval, &b->condsd))
                    return pl_fail(err, PL_EDATA, "no conditional mode of %s", stats_lmm_re_name(fit, t));
                b->grp = str_dup(stats_lmm_re_group(fit, t));
                b->term = str_dup(stats_lmm_re_colname(fit, t, j));
                b->level = str_dup(stats_lmm_re_level(fit, t, l));
                if (!b->grp || !b->term || !b->level)
                    return pl_fail(err, PL_ENOMEM, "out of memory");
            }
    return PL_OK;
}

/* Each row's outcome, fitted value and fixed part (fit_options.store_obs). */
static int fill_obs(fit_result *r, const stats_lmm_fit *fit, const stats_lm_fit *lm, pl_err *err)
{
    const stats_design *d = fit ? stats_lmm_design(fit) : stats_lm_design(lm);
    size_t n = stats_design_n(d);
    r->obs_y = malloc(n * sizeof *r->obs_y);
    r->obs_fitted = malloc(n * sizeof *r->obs_fitted);
    r->obs_fixed = malloc(n * sizeof *r->obs_fixed);
    if (!r->obs_y || !r->obs_fitted || !r->obs_fixed)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    memcpy(r->obs_y, stats_design_y(d), n * sizeof *r->obs_y);
    if (fit) {
        if (stats_lmmstat_fitted(fit, r->obs_fixed, r->obs_fitted))
            return pl_fail(err, PL_EDATA, "fitted values");
    } else {
        memcpy(r->obs_fitted, stats_lm_fitted(lm), n * sizeof *r->obs_fitted);
        memcpy(r->obs_fixed, stats_lm_fitted(lm), n * sizeof *r->obs_fixed);
    }
    r->nobs = n;
    return PL_OK;
}

/* Profile-likelihood intervals of every parameter on the ML deviance (stats/lmmstat.h),
 * refitting a REML fit by ML on the same design first. */
static int profile_intervals(const stats_lmm_fit *fit, double level, fit_result *r, pl_err *err)
{
    stats_lmm_fit *ml = NULL;
    const stats_lmm_fit *use = fit;
    int s;
    if (stats_lmm_reml(fit)) {
        stats_lmm_options lo = *stats_lmm_options_used(fit);
        lo.reml = 0;
        stats_lmm_error le = {0};
        if ((s = stats_lmm_fit_design_weighted(stats_lmm_design(fit), stats_lmm_weights(fit), &lo, &ml, &le))) {
            stats_lmm_free(ml);
            return pl_fail(err, lmm_code(s), "ML refit for profile intervals: %s%s%s", stats_lmm_strerror(s),
                           le.msg[0] ? ": " : "", le.msg);
        }
        use = ml;
    }
    size_t n = stats_lmmstat_profile_count(use);
    stats_lmmstat_ci *ci = calloc(n, sizeof *ci);
    r->confint = calloc(n, sizeof *r->confint);
    int rc = PL_OK;
    if (!ci || !r->confint)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    else if ((s = stats_lmmstat_profile_ci(use, level, ci)))
        rc = pl_fail(err, s == STATS_LMM_E_NOMEM ? PL_ENOMEM : PL_EDATA, "profile intervals: %s", stats_lmm_strerror(s));
    for (size_t i = 0; !rc && i < n; i++) {
        fit_ci *c = &r->confint[r->nconfint++];
        *c = (fit_ci){.term = str_dup(ci[i].term), .lower = ci[i].lower, .upper = ci[i].upper, .level = level,
                      .method = "profile"};
        if (!c->term)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    free(ci);
    stats_lmm_free(ml);
    return rc;
}

/* R^2, ICC, the intervals asked for and the equal-slopes test of a decomposition. */
static int fill_summaries(const stats_infer *ic, const stats_design *d, const stats_lmm_fit *fit, const stats_lm_fit *lm,
                          const fit_options *o, fit_result *r, pl_err *err)
{
    const double *beta = lm ? stats_lm_beta(lm) : stats_lmm_beta(fit), *vcov = lm ? stats_lm_vcov(lm) : stats_lmm_vcov(fit);
    int s;
    r->conf_level = o->conf_level;
    if (lm) {
        /* A linear model has one R^2 (summary.lm's) for both, and no grouping. */
        r->r2_marginal = r->r2_conditional = stats_lm_r2(lm);
    } else {
        stats_lmmstat_r2 r2;
        if ((s = stats_lmmstat_r2_compute(fit, &r2)))
            return pl_fail(err, s == STATS_LMM_E_NOMEM ? PL_ENOMEM : PL_EDATA, "R^2: %s", stats_lmm_strerror(s));
        r->r2_marginal = r2.marginal;
        r->r2_conditional = r2.conditional;
    }
    r->nicc = fit ? stats_lmm_ngroupfactors(fit) : 0;
    if (!(r->icc = calloc(r->nicc ? r->nicc : 1, sizeof *r->icc)))
        return pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t g = 0; g < r->nicc; g++) {
        if (!(r->icc[g].group = str_dup(stats_lmm_groupfactor_name(fit, g))))
            return pl_fail(err, PL_ENOMEM, "out of memory");
        if (stats_lmmstat_icc(fit, g, &r->icc[g].icc))
            return pl_fail(err, PL_EDATA, "ICC of %s", r->icc[g].group);
    }
    if (o->confint == FIT_CI_WALD) {
        if (!(o->conf_level > 0 && o->conf_level < 1))
            return pl_fail(err, PL_EUSAGE, "confidence level %g is not between 0 and 1", o->conf_level);
        r->nconfint = r->p;
        if (!(r->confint = calloc(r->p ? r->p : 1, sizeof *r->confint)))
            return pl_fail(err, PL_ENOMEM, "out of memory");
        for (size_t j = 0; j < r->p; j++) {
            fit_ci *c = &r->confint[j];
            if (!(c->term = str_dup(stats_design_colname(d, j))))
                return pl_fail(err, PL_ENOMEM, "out of memory");
            stats_lmmstat_wald(beta[j], sqrt(vcov[j * r->p + j]), o->conf_level, &c->lower, &c->upper);
            c->level = o->conf_level;
            c->method = "wald";
        }
    }
    if (o->confint == FIT_CI_PROFILE) {
        if (!fit)
            return pl_fail(err, PL_EUNSUPPORTED, "--confint profile is for mixed models; a linear model takes --confint wald");
        int prc = profile_intervals(fit, o->conf_level, r, err);
        if (prc)
            return prc;
    }
    if (o->decompose) {
        char wn[600], bn[600];
        snprintf(wn, sizeof wn, "within(%s, %s)", o->decompose, o->decompose_group);
        snprintf(bn, sizeof bn, "between(%s, %s)", o->decompose, o->decompose_group);
        size_t jw = coef_named(d, wn), jb = coef_named(d, bn), p = r->p;
        if (jw == p || jb == p)
            return pl_fail(err, PL_EDATA, "the fit has no coefficients %s and %s", wn, bn);
        double *l = calloc(p, sizeof *l);
        if (!l)
            return pl_fail(err, PL_ENOMEM, "out of memory");
        l[jw] = 1;
        l[jb] = -1;
        stats_ddf_ttest t;
        stats_infer_error ie;
        s = stats_infer_contrast(ic, l, "equal-slopes test", &t, &ie);
        free(l);
        if (s)
            return infer_fail(s, &ie, err);
        size_t js[2] = {jw, jb};
        for (int k = 0; k < 2; k++) {
            const fit_coef *c = &r->inference[0].coef[js[k]];
            double q = stats_ddf_qt(0.5 + 0.5 * o->conf_level, c->df);
            r->slope_coef[k] = js[k];
            r->slope_lower[k] = c->estimate - q * c->std_error;
            r->slope_upper[k] = c->estimate + q * c->std_error;
        }
        r->has_equal_slopes = 1;
        r->equal_slopes = (fit_coef){.term = str_dup("within - between"), .estimate = t.estimate,
                                     .std_error = t.se, .df = t.df, .t_value = t.t, .p_value = t.p};
        if (!r->equal_slopes.term)
            return pl_fail(err, PL_ENOMEM, "out of memory");
    }
    return PL_OK;
}

/* stats_formula_parse (or, names_only, stats_formula_parse_names) with its errors as pl codes. */
static int parse_checked(const char *formula_text, int names_only, stats_formula **f, pl_err *err)
{
    stats_formula_error fe = {0};
    int s = names_only ? stats_formula_parse_names(formula_text, f, &fe) : stats_formula_parse(formula_text, f, &fe);
    if (s == STATS_FORMULA_E_SYNTAX)
        return pl_fail(err, PL_EUSAGE, "formula \"%s\": at position %zu: %s", formula_text, fe.pos, fe.msg);
    if (s)
        return pl_fail(err, s == STATS_FORMULA_E_NOMEM ? PL_ENOMEM : s == STATS_FORMULA_E_UNSUPPORTED ? PL_EUNSUPPORTED : PL_EUSAGE,
                       "formula \"%s\": %s%s%s", formula_text, stats_formula_strerror(s), fe.msg[0] ? ": " : "", fe.msg);
    return PL_OK;
}

typedef struct compare_spec {
    const char *outcome, *by, *group;
} compare_spec;

/* A column name safe to write into a formula: letters, digits, '_' and '.', not starting with a digit. */
static int formula_name_ok(const char *s)
{
    if (!s || !*s || (*s >= '0' && *s <= '9'))
        return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') || *s == '_' || *s == '.'))
            return 0;
    return 1;
}

static int fit_core_parsed(sqlite3 *db, const char *view, const char *formula_text, const fit_options *op,
                           const stats_lmm_options *lop, const compare_spec *cmp, stats_formula *f, fit_result **out, pl_err *err);

static int fit_core(sqlite3 *db, const char *view, const char *formula_text, const fit_options *opt,
                    const compare_spec *cmp, fit_result **out, pl_err *err)
{
    *out = NULL;
    fit_options o;
    if (opt)
        o = *opt;
    else
        fit_options_default(&o);
    if (!db || !view || !formula_text)
        return pl_fail(err, PL_EUSAGE, "fit needs a database, a view and a formula");
    if ((unsigned)o.ddf >= FIT_DDF_COUNT)
        return pl_fail(err, PL_EUSAGE, "unknown df method %d", (int)o.ddf);
    if (o.ddf == FIT_DDF_KENWARD_ROGER && !o.reml)
        return pl_fail(err, PL_EUSAGE, "Kenward-Roger df exist only for REML fits (drop --ml or choose another --ddf)");
    stats_lmm_options lo;
    stats_lmm_options_default(&lo);
    if (o.lmm)
        lo = *o.lmm;
    lo.reml = o.reml != 0;

    /* --decompose X --group G adds within(X, G) + between(X, G) to the formula. */
    char *decomposed = NULL;
    if (o.decompose) {
        if (!formula_name_ok(o.decompose) || !formula_name_ok(o.decompose_group))
            return pl_fail(err, PL_EUSAGE, "--decompose and --group take plain column names (letters, digits, _ and .)");
        size_t len = strlen(formula_text) + 2 * strlen(o.decompose) + 2 * strlen(o.decompose_group) + 40;
        if (!(decomposed = malloc(len)))
            return pl_fail(err, PL_ENOMEM, "out of memory");
        snprintf(decomposed, len, "%s + within(%s, %s) + between(%s, %s)", formula_text, o.decompose,
                 o.decompose_group, o.decompose, o.decompose_group);
        formula_text = decomposed;
    }
    /* The names are checked against the view before the formula is expanded: a misspelt
     * name is reported as such even in a formula too large to expand. */
    stats_formula *f = NULL;
    int rc = parse_checked(formula_text, 1, &f, err);
    if (rc) {
        free(decomposed);
        return rc;
    }
    rc = fit_core_parsed(db, view, formula_text, &o, &lo, cmp, f, out, err);
    free(decomposed);
    return rc;
}

/* The data, formula, design and fit of one model, as prepare() leaves them. */
typedef struct prepared {
    frame_data fd;
    stats_formula *f;
    stats_design_column *dcols;
    stats_design *d;
    stats_lmm_fit *fit;       /* a mixed model, or */
    stats_lm_fit *lm;         /* a linear model (no random-effects term) */
    double *w;          /* the prior weights, or NULL */
    int fit_status;     /* STATS_LMM_OK or STATS_LMM_E_NO_CONVERGENCE */
} prepared;

static void prepared_free(prepared *pp)
{
    stats_lmm_free(pp->fit);
    stats_lm_free(pp->lm);
    free(pp->w);
    stats_design_free(pp->d);
    free(pp->dcols);
    frame_free(&pp->fd);
    stats_formula_free(pp->f);
    memset(pp, 0, sizeof *pp);
}

/* Checks the names of the names-only parse fn (which it frees) against the view, parses the
 * formula, reads the rows, builds the design and fits it with lo.  On error *pp is freed. */
static int prepare(sqlite3 *db, const char *view, const char *formula_text, const fit_options *o,
                   const stats_lmm_options *lo, stats_formula *fn, prepared *pp, pl_err *err)
{
    memset(pp, 0, sizeof *pp);
    int rc = PL_OK, s;
    int is_lm = fn->nranef == 0;
    if (o->weights && !is_lm && o->ddf == FIT_DDF_KENWARD_ROGER) {
        stats_formula_free(fn);
        return pl_fail(err, PL_EUNSUPPORTED, "--weights: Kenward-Roger df of a weighted mixed model are not supported (use Satterthwaite or containment)");
    }
    frame_data *fd = &pp->fd;
    if (!db_relation_exists(db, view))
        rc = pl_fail(err, PL_ENOTFOUND, "no view or table named %s (list them with: pitchlab sql)", view);
    if (!rc)
        rc = formula_columns(fn, o->weights, fd, err);
    for (size_t c = 0; !rc && c < fd->rows.ncol; c++)
        if (!db_column_exists(db, view, fd->rows.col[c].name))
            rc = pl_fail(err, PL_ENOTFOUND, "%s has no column %s (named by the formula)", view, fd->rows.col[c].name);
    stats_formula_free(fn);
    if (!rc)
        rc = parse_checked(formula_text, 0, &pp->f, err);
    if (!rc)
        rc = fit_view_rows_read(db, view, &fd->rows, err);
    if (!rc && fd->rows.n == 0)
        rc = fd->rows.dropped ? pl_fail(err, PL_EDATA, "%s: all %zu rows have NULL in a column of the formula", view, fd->rows.dropped)
                         : pl_fail(err, PL_EDATA, "%s has no rows", view);
    if (!rc)
        rc = apply_orders(fd, pp->f, o, err);
    if (!rc && !(pp->dcols = calloc(fd->rows.ncol, sizeof *pp->dcols)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc) {
        for (size_t c = 0; c < fd->rows.ncol; c++)
            pp->dcols[c] = (stats_design_column){.name = fd->rows.col[c].name,
                                           .type = fd->rows.col[c].is_text ? STATS_DESIGN_TEXT : STATS_DESIGN_NUMERIC,
                                           .num = fd->rows.col[c].num, .text = (const char *const *)fd->rows.col[c].text,
                                           .levels = (const char *const *)fd->order[c].levels,
                                           .nlevels = fd->order[c].nlevels};
        stats_design_frame fr = {.n = fd->rows.n, .ncol = fd->rows.ncol, .cols = pp->dcols};
        stats_design_error de = {{0}};
        if ((s = stats_design_build(pp->f, &fr, &pp->d, &de)))
            rc = pl_fail(err, design_code(s), "%s: %s", view, de.msg[0] ? de.msg : stats_design_strerror(s));
    }
    size_t wc = 0;
    while (!rc && o->weights && strcmp(fd->rows.col[wc].name, o->weights) != 0)
        wc++;
    if (!rc && o->weights && fd->rows.col[wc].is_text)
        rc = pl_fail(err, PL_EDATA, "%s: the weights column %s is not numeric", view, o->weights);
    if (!rc && o->weights) {
        if (!(pp->w = malloc(fd->rows.n * sizeof *pp->w)))
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
        else
            memcpy(pp->w, fd->rows.col[wc].num, fd->rows.n * sizeof *pp->w);
    }
    if (!rc && is_lm) {
        stats_lm_error le = {{0}};
        if ((s = stats_lm_fit_design(pp->d, pp->w, &pp->lm, &le)))
            rc = pl_fail(err, s == STATS_LM_E_NOMEM ? PL_ENOMEM : PL_EDATA, "%s: %s%s%s", view, stats_lm_strerror(s),
                         le.msg[0] ? ": " : "", le.msg);
    } else if (!rc) {
        stats_lmm_error le = {0};
        s = stats_lmm_fit_design_weighted(pp->d, pp->w, lo, &pp->fit, &le);
        pp->fit_status = s;
        if (s && s != STATS_LMM_E_NO_CONVERGENCE)
            rc = pl_fail(err, lmm_code(s), "%s: %s%s%s", view, stats_lmm_strerror(s), le.msg[0] ? ": " : "", le.msg);
    }
    if (rc)
        prepared_free(pp);
    return rc;
}

/* fit_core after the names-only parse fn (which it frees). */
static int fit_core_parsed(sqlite3 *db, const char *view, const char *formula_text, const fit_options *op,
                           const stats_lmm_options *lop, const compare_spec *cmp, stats_formula *fn, fit_result **out, pl_err *err)
{
    fit_options o = *op;
    prepared pp;
    int rc = prepare(db, view, formula_text, op, lop, fn, &pp, err);
    if (rc)
        return rc;
    frame_data fd = pp.fd;
    stats_formula *f = pp.f;
    stats_design *d = pp.d;
    stats_lmm_fit *fit = pp.fit;
    const stats_lm_fit *lm = pp.lm;
    fit_result *r = NULL;
    stats_infer *ic = NULL;
    const char **factors = NULL;
    sbuf ob;
    sbuf_init(&ob);

    if (!rc && !(r = calloc(1, sizeof *r)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc) {
        r->kind = str_dup(cmp ? "compare" : "fit");
        r->view = str_dup(view);
        r->formula = str_dup(formula_text);
        r->label = o.label ? str_dup(o.label) : NULL;
        options_json(&o, fit ? stats_lmm_options_used(fit) : lop, &ob);
        r->options_json = str_dup(sbuf_str(&ob));
        /* A linear model has one set of tests, on the residual df. */
        r->model = lm ? "lm" : "lmm";
        r->reml = lm ? 0 : o.reml != 0;
        r->ddf = lm ? FIT_DDF_SATTERTHWAITE : o.ddf;
        r->weights = o.weights ? str_dup(o.weights) : NULL;
        r->adjust = o.adjust;
        r->n_dropped = fd.rows.dropped;
        if (data_hash(&fd, r->data_hash))
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
        db_now(r->created_at, sizeof r->created_at);
        if (!r->kind || !r->view || !r->formula || (o.label && !r->label) || !r->options_json || sbuf_failed(&ob) ||
            (o.weights && !r->weights))
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    if (!rc)
        rc = lm ? fill_fit_lm(r, lm, err) : fill_fit(r, fit, err);
    if (!rc) {
        stats_infer_error ie;
        int s = lm ? stats_infer_alloc_lm(lm, f, &ic, &ie) : stats_infer_alloc_lmm(fit, f, infer_of(o.ddf), &ic, &ie);
        if (s)
            rc = infer_fail(s, &ie, err);
    }
    if (!rc) {
        /* Type III rows for every term; emmeans for every categorical main effect. */
        r->nanova = stats_infer_nterms(ic);
        factors = calloc(r->nanova ? r->nanova : 1, sizeof *factors);
        if (!factors)
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
        else
            stats_infer_factors(ic, factors, &r->npairwise);
    }
    if (!rc)
        rc = fill_inference(ic, d, FIT_DDF_SATTERTHWAITE, &o, r, factors, err);
    if (!rc && r->ddf != FIT_DDF_SATTERTHWAITE)
        rc = fill_inference(ic, d, o.ddf, &o, r, factors, err);
    if (!rc)
        rc = fill_summaries(ic, d, fit, lm, &o, r, err);
    if (!rc && o.trend)
        rc = fill_trends(ic, d, &o, r, factors, err);
    if (!rc && fit)
        rc = fill_ranef(r, fit, err);
    if (!rc && o.store_obs)
        rc = fill_obs(r, fit, lm, err);
    if (!rc && cmp) {
        r->compare_factor = str_dup(cmp->by);
        rc = r->compare_factor ? level_stats(&fd, d, cmp->outcome, cmp->by, cmp->group, r, err)
                               : pl_fail(err, PL_ENOMEM, "out of memory");
    }
    if (!rc && !o.defer_store)
        rc = store(db, r, err);

    stats_infer_free(ic);
    free(factors);
    sbuf_free(&ob);
    prepared_free(&pp);
    if (rc) {
        fit_result_free(r);
        return rc;
    }
    *out = r;
    return PL_OK;
}

int fit_result_store(sqlite3 *db, fit_result *r, pl_err *err)
{
    if (!db || !r)
        return pl_fail(err, PL_EUSAGE, "fit_result_store: no database or result");
    if (r->id)
        return pl_fail(err, PL_EUSAGE, "fit_result_store: the result is stored already (fit %lld)", r->id);
    return store(db, r, err);
}

int fit_run(sqlite3 *db, const char *view, const char *formula_text, const fit_options *o, fit_result **out,
            pl_err *err)
{
    if (!out)
        return pl_fail(err, PL_EUSAGE, "fit_run: no result pointer");
    return fit_core(db, view, formula_text, o, NULL, out, err);
}

int fit_compare(sqlite3 *db, const char *view, const char *outcome, const char *by, const char *group,
                const fit_options *o, fit_result **out, pl_err *err)
{
    if (!out)
        return pl_fail(err, PL_EUSAGE, "fit_compare: no result pointer");
    *out = NULL;
    const char *names[3] = {outcome, by, group};
    for (int i = 0; i < 3; i++)
        if (!formula_name_ok(names[i]))
            return pl_fail(err, PL_EUSAGE, "compare: \"%s\" is not a plain column name (letters, digits, _ and .)",
                           names[i] ? names[i] : "(null)");
    if (!strcmp(by, group) || !strcmp(outcome, by) || !strcmp(outcome, group))
        return pl_fail(err, PL_EUSAGE, "compare: --outcome, --by and --group must be three different columns");
    char text[1024];
    snprintf(text, sizeof text, "%s ~ %s + (1 | %s)", outcome, by, group);
    compare_spec cs = {outcome, by, group};
    return fit_core(db, view, text, o, &cs, out, err);
}

/* ---- likelihood-ratio test of two stored fits ------------------------------------------ */

void fit_lrt_free(fit_lrt *t)
{
    if (!t)
        return;
    for (int k = 0; k < 2; k++) {
        free(t->models[k].name);
        free(t->models[k].view);
        free(t->models[k].formula);
        free(t->models[k].weights);
    }
    free(t);
}

static int lookup_fit(sqlite3 *db, const char *name, fit_lrt_model *m, pl_err *err)
{
    const char *sql = db_query_text("sql/queries/fit_lookup.sql");
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in sql/queries/fit_lookup.sql");
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        return db_fail(db, "sql/queries/fit_lookup.sql", err);
    sqlite3_bind_text(st, 1, name, -1, SQLITE_TRANSIENT);
    int rc = PL_OK, s = sqlite3_step(st);
    if (s == SQLITE_ROW) {
        m->fit_id = sqlite3_column_int64(st, 0);
        m->name = str_dup(name);
        m->view = str_dup((const char *)sqlite3_column_text(st, 2));
        m->formula = str_dup((const char *)sqlite3_column_text(st, 3));
        const char *w = (const char *)sqlite3_column_text(st, 4);
        m->weights = w ? str_dup(w) : NULL;
        if (!m->name || !m->view || !m->formula || (w && !m->weights))
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    } else if (s == SQLITE_DONE) {
        rc = pl_fail(err, PL_ENOTFOUND, "no stored fit named %s (name it with fit --name, or give its id)", name);
    } else {
        rc = db_fail(db, "looking up a fit", err);
    }
    sqlite3_finalize(st);
    return rc;
}

int fit_lrt_run(sqlite3 *db, const char *name1, const char *name2, fit_lrt **out, pl_err *err)
{
    if (!out || !db || !name1 || !name2)
        return pl_fail(err, PL_EUSAGE, "fit_lrt_run: missing argument");
    *out = NULL;
    fit_lrt *t = calloc(1, sizeof *t);
    if (!t)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    const char *names[2] = {name1, name2};
    fit_options o;
    fit_options_default(&o);
    stats_lmm_options lo;
    stats_lmm_options_default(&lo);
    lo.reml = 0;
    int rc = PL_OK;
    for (int k = 0; !rc && k < 2; k++) {
        fit_lrt_model *m = &t->models[k];
        rc = lookup_fit(db, names[k], m, err);
        stats_formula *fn = NULL;
        if (!rc)
            rc = parse_checked(m->formula, 1, &fn, err);
        prepared pp;
        o.weights = m->weights;
        if (!rc)
            rc = prepare(db, m->view, m->formula, &o, &lo, fn, &pp, err);
        if (rc)
            break;
        if (pp.lm) {
            /* a linear model beside a mixed one, as anova(lmer, lm) allows */
            m->model = "lm";
            m->nobs = stats_design_n(pp.d);
            m->npar = stats_lm_npar(pp.lm);
            m->loglik = stats_lm_loglik(pp.lm);
            m->deviance = -2 * m->loglik;
            m->aic = stats_lm_aic(pp.lm);
            m->bic = stats_lm_bic(pp.lm);
        } else {
            m->model = "lmm";
            m->nobs = stats_lmm_n(pp.fit);
            m->npar = stats_lmm_loglik_df(pp.fit);
            m->deviance = stats_lmm_criterion(pp.fit);
            m->loglik = stats_lmm_loglik(pp.fit);
            m->aic = stats_lmm_aic(pp.fit);
            m->bic = stats_lmm_bic(pp.fit);
        }
        if (pp.fit_status == STATS_LMM_E_NO_CONVERGENCE)
            rc = pl_fail(err, PL_EDATA, "%s: the ML refit did not converge", names[k]);
        prepared_free(&pp);
    }
    if (!rc && t->models[0].nobs != t->models[1].nobs)
        rc = pl_fail(err, PL_EDATA, "%s uses %zu rows and %s %zu: models of different data cannot be compared", name1,
                     t->models[0].nobs, name2, t->models[1].nobs);
    if (!rc && t->models[0].npar == t->models[1].npar)
        rc = pl_fail(err, PL_EUSAGE, "%s and %s have the same number of parameters (%zu): not nested", name1, name2,
                     t->models[0].npar);
    if (!rc && t->models[0].npar > t->models[1].npar) {
        fit_lrt_model m = t->models[0];
        t->models[0] = t->models[1];
        t->models[1] = m;
    }
    if (!rc && stats_lmmstat_lrt(t->models[0].deviance, t->models[0].npar, t->models[1].deviance, t->models[1].npar,
                           &t->chisq, &t->df, &t->p))
        rc = pl_fail(err, PL_EDATA, "likelihood-ratio test: non-finite deviance");
    if (rc) {
        fit_lrt_free(t);
        return rc;
    }
    *out = t;
    return PL_OK;
}

/* ---- JSON ----------------------------------------------------------------------------- */

static void jkey(sbuf *b, const char *k)
{
    sbuf_add_json_string(b, k);
    sbuf_adds(b, ":");
}

static void jnum(sbuf *b, const char *k, double v)
{
    jkey(b, k);
    sbuf_add_json_number(b, v);
    sbuf_adds(b, ",");
}

static void jstr(sbuf *b, const char *k, const char *v)
{
    jkey(b, k);
    if (v)
        sbuf_add_json_string(b, v);
    else
        sbuf_adds(b, "null");
    sbuf_adds(b, ",");
}

/* Replaces the trailing comma of an object or array body by `close`. */
static void jclose(sbuf *b, const char *close)
{
    if (b->len && b->s[b->len - 1] == ',')
        b->s[--b->len] = '\0';
    sbuf_adds(b, close);
}

static const char *json_suffix(fit_ddf_method m)
{
    return m == FIT_DDF_KENWARD_ROGER ? "kenward_roger" : m == FIT_DDF_CONTAINMENT ? "containment" : "satterthwaite";
}

/* which: 0 unadjusted, 1 Tukey, 2 the fit's adjustment. */
static void json_contrasts(sbuf *b, const fit_pairwise *pw, int which)
{
    sbuf_adds(b, "[");
    for (size_t i = 0; i < pw->ncontrasts; i++) {
        const fit_contrast *c = &pw->contrasts[i];
        sbuf_adds(b, "{");
        jstr(b, "contrast", c->contrast);
        jnum(b, "estimate", c->estimate);
        jnum(b, "SE", c->std_error);
        jnum(b, "df", c->df);
        jnum(b, "lower_CL", which == 1 ? c->lower_cl_tukey : which == 2 ? c->lower_cl_adjusted : c->lower_cl);
        jnum(b, "upper_CL", which == 1 ? c->upper_cl_tukey : which == 2 ? c->upper_cl_adjusted : c->upper_cl);
        jnum(b, "t_ratio", c->t_value);
        jnum(b, "p_value", which == 1 ? c->p_tukey : which == 2 ? c->p_adjusted : c->p_value);
        jclose(b, "},");
    }
    jclose(b, "],");
}

void fit_result_json(const fit_result *r, sbuf *b)
{
    sbuf_adds(b, "{");
    jkey(b, "fit_id");
    sbuf_addf(b, "%lld,", r->id);
    jstr(b, "kind", r->kind);
    jstr(b, "label", r->label);
    jstr(b, "view", r->view);
    jstr(b, "formula", r->formula);
    jstr(b, "model", r->model);
    jstr(b, "weights", r->weights);
    if (r->options_json) {
        jkey(b, "options");
        sbuf_adds(b, r->options_json);
        sbuf_adds(b, ",");
    }
    jkey(b, "REML");
    sbuf_adds(b, r->reml ? "true," : "false,");
    jstr(b, "estimation", r->model && !strcmp(r->model, "lm") ? "least squares" : r->reml ? "REML" : "ML");
    jstr(b, "ddf_method", fit_ddf_name(r->ddf));
    jkey(b, "nobs");
    sbuf_addf(b, "%zu,", r->n_used);
    jkey(b, "n_dropped");
    sbuf_addf(b, "%zu,", r->n_dropped);
    jkey(b, "ngroups");
    sbuf_adds(b, "{");
    for (size_t g = 0; g < r->ngroups; g++) {
        jkey(b, r->groups[g].factor);
        sbuf_addf(b, "%zu,", r->groups[g].nlevels);
    }
    jclose(b, "},");
    jkey(b, "fixef");
    sbuf_adds(b, "[");
    for (size_t j = 0; j < r->p; j++) {
        const fit_coef *c = &r->inference[0].coef[j];
        sbuf_adds(b, "{");
        jstr(b, "term", c->term);
        jnum(b, "estimate", c->estimate);
        jnum(b, "std_error", c->std_error);
        jnum(b, "df_satterthwaite", c->df);
        jnum(b, "t_value", c->t_value);
        jnum(b, "p_satterthwaite", c->p_value);
        if (r->ninference > 1) {
            const fit_coef *k = &r->inference[1].coef[j];
            char key[64];
            const char *sfx = json_suffix(r->inference[1].method);
            if (r->inference[1].method == FIT_DDF_KENWARD_ROGER) {
                snprintf(key, sizeof key, "se_%s", sfx);
                jnum(b, key, k->std_error);
            }
            snprintf(key, sizeof key, "df_%s", sfx);
            jnum(b, key, k->df);
            snprintf(key, sizeof key, "t_%s", sfx);
            jnum(b, key, k->t_value);
            snprintf(key, sizeof key, "p_%s", sfx);
            jnum(b, key, k->p_value);
        }
        jclose(b, "},");
    }
    jclose(b, "],");
    jkey(b, "varcorr");
    sbuf_adds(b, "{\"table\":[");
    for (size_t i = 0; i < r->nvarcomp; i++) {
        const fit_varcomp *v = &r->varcomp[i];
        sbuf_adds(b, "{");
        jstr(b, "grp", v->grp);
        jstr(b, "var1", v->var1);
        jstr(b, "var2", v->var2);
        jnum(b, "vcov", v->vcov);
        jnum(b, "sdcor", v->sdcor);
        jclose(b, "},");
    }
    jclose(b, "]},");
    jnum(b, "residual_variance", r->sigma * r->sigma);
    jnum(b, "sigma", r->sigma);
    jnum(b, "REMLcrit", r->reml ? r->criterion : NAN);
    jnum(b, "deviance_ML", r->reml ? NAN : r->criterion);
    jnum(b, "minus2logLik", -2 * r->loglik);
    jnum(b, "logLik", r->loglik);
    jkey(b, "logLik_df");
    sbuf_addf(b, "%zu,", r->loglik_df);
    jnum(b, "AIC", r->aic);
    jnum(b, "BIC", r->bic);
    jkey(b, "singular");
    sbuf_adds(b, r->singular ? "true," : "false,");
    jkey(b, "r2");
    sbuf_adds(b, "{");
    jnum(b, "marginal", r->r2_marginal);
    jnum(b, "conditional", r->r2_conditional);
    jclose(b, "},");
    if (r->trend_var) {
        jstr(b, "trend_var", r->trend_var);
        jkey(b, "trends");
        sbuf_adds(b, "[");
        for (size_t i = 0; i < r->ntrends; i++) {
            const fit_trend *t = &r->trends[i];
            sbuf_adds(b, "{");
            jstr(b, "factor", t->factor);
            jstr(b, "level", t->level);
            jnum(b, "trend", t->trend);
            jnum(b, "se", t->se);
            jnum(b, "df", t->df);
            jnum(b, "lower", t->lower);
            jnum(b, "upper", t->upper);
            jnum(b, "t", t->t);
            jnum(b, "p", t->p);
            jclose(b, "},");
        }
        jclose(b, "],");
    }
    jkey(b, "ranef");
    sbuf_adds(b, "[");
    for (size_t i = 0; i < r->nranef; i++) {
        sbuf_adds(b, "{");
        jstr(b, "grpvar", r->ranef[i].grp);
        jstr(b, "term", r->ranef[i].term);
        jstr(b, "level", r->ranef[i].level);
        jnum(b, "condval", r->ranef[i].condval);
        jnum(b, "condsd", r->ranef[i].condsd);
        jclose(b, "},");
    }
    jclose(b, "],");
    jkey(b, "icc");
    sbuf_adds(b, "[");
    for (size_t g = 0; g < r->nicc; g++) {
        sbuf_adds(b, "{");
        jstr(b, "group", r->icc[g].group);
        jnum(b, "icc", r->icc[g].icc);
        jclose(b, "},");
    }
    jclose(b, "],");
    if (r->nconfint) {
        jkey(b, "confint");
        sbuf_adds(b, "[");
        for (size_t i = 0; i < r->nconfint; i++) {
            const fit_ci *c = &r->confint[i];
            sbuf_adds(b, "{");
            jstr(b, "term", c->term);
            jnum(b, "lower", c->lower);
            jnum(b, "upper", c->upper);
            jnum(b, "level", c->level);
            jstr(b, "method", c->method);
            jclose(b, "},");
        }
        jclose(b, "],");
    }
    if (r->has_equal_slopes) {
        const fit_coef *e = &r->equal_slopes;
        jkey(b, "equal_slopes");
        sbuf_adds(b, "{");
        jstr(b, "contrast", e->term);
        jkey(b, "slopes");
        sbuf_adds(b, "[");
        for (int k = 0; k < 2; k++) {
            const fit_coef *c = &r->inference[0].coef[r->slope_coef[k]];
            sbuf_adds(b, "{");
            jstr(b, "term", c->term);
            jnum(b, "estimate", c->estimate);
            jnum(b, "se", c->std_error);
            jnum(b, "df", c->df);
            jnum(b, "p", c->p_value);
            jnum(b, "lower", r->slope_lower[k]);
            jnum(b, "upper", r->slope_upper[k]);
            jclose(b, "},");
        }
        jclose(b, "],");
        jnum(b, "estimate", e->estimate);
        jnum(b, "se", e->std_error);
        jnum(b, "df", e->df);
        jnum(b, "t", e->t_value);
        jnum(b, "p", e->p_value);
        jclose(b, "},");
    }
    jkey(b, "convergence");
    sbuf_adds(b, "{");
    jkey(b, "converged");
    sbuf_adds(b, r->converged ? "true," : "false,");
    jstr(b, "optimizer", FIT_OPTIMIZER_NAME);
    jkey(b, "iterations");
    sbuf_addf(b, "%zu,", r->iterations);
    jkey(b, "feval");
    sbuf_addf(b, "%zu,", r->evaluations);
    jnum(b, "max_grad", r->max_grad);
    jstr(b, "optimizer_message", r->optimizer_message);
    jclose(b, "},");
    for (size_t k = 0; k < r->ninference; k++) {
        char key[64];
        snprintf(key, sizeof key, "anova_type3_%s", json_suffix(r->inference[k].method));
        jkey(b, key);
        sbuf_adds(b, "{\"rows\":[");
        for (size_t t = 0; t < r->nanova; t++) {
            const fit_ftest *a = &r->inference[k].anova[t];
            sbuf_adds(b, "{");
            jstr(b, "term", a->term);
            jnum(b, "sum_sq", a->sum_sq);
            jnum(b, "mean_sq", a->mean_sq);
            jnum(b, "num_df", a->num_df);
            jnum(b, "den_df", a->den_df);
            jnum(b, "F_value", a->f_value);
            jnum(b, "p_value", a->p_value);
            jclose(b, "},");
        }
        jclose(b, "]},");
    }
    jkey(b, "pairwise");
    sbuf_adds(b, "[");
    for (size_t q = 0; q < r->npairwise; q++) {
        sbuf_adds(b, "{");
        char spec[300];
        snprintf(spec, sizeof spec, "~%s", r->inference[0].pairwise[q].factor);
        jstr(b, "spec", spec);
        for (size_t k = 0; k < r->ninference; k++) {
            const fit_pairwise *pw = &r->inference[k].pairwise[q];
            jkey(b, json_suffix(r->inference[k].method));
            sbuf_adds(b, "{");
            jstr(b, "spec", spec);
            jkey(b, "emmeans");
            sbuf_adds(b, "[");
            for (size_t i = 0; i < pw->nlevels; i++) {
                const fit_emmean *e = &pw->emmeans[i];
                sbuf_adds(b, "{");
                jstr(b, "level", e->level);
                jnum(b, "emmean", e->emmean);
                jnum(b, "SE", e->std_error);
                jnum(b, "df", e->df);
                jnum(b, "lower_CL", e->lower_cl);
                jnum(b, "upper_CL", e->upper_cl);
                jnum(b, "t_ratio", e->t_value);
                jnum(b, "p_value", e->p_value);
                jclose(b, "},");
            }
            jclose(b, "],");
            jkey(b, "pairwise_unadjusted");
            json_contrasts(b, pw, 0);
            jkey(b, "pairwise_tukey");
            json_contrasts(b, pw, 1);
            jstr(b, "adjust", stats_contrast_adjust_name(pw->adjust));
            if (pw->adjust != STATS_CONTRAST_ADJUST_TUKEY && pw->adjust != STATS_CONTRAST_ADJUST_NONE) {
                char key[64];
                snprintf(key, sizeof key, "pairwise_%s", stats_contrast_adjust_name(pw->adjust));
                jkey(b, key);
                json_contrasts(b, pw, 2);
            }
            jclose(b, "},");
        }
        jclose(b, "},");
    }
    jclose(b, "],");
    if (r->compare_factor) {
        jstr(b, "compare_factor", r->compare_factor);
        jkey(b, "level_summary");
        sbuf_adds(b, "[");
        for (size_t i = 0; i < r->nlevel_stats; i++) {
            const fit_level_stat *ls = &r->level_stats[i];
            sbuf_adds(b, "{");
            jstr(b, "level", ls->level);
            jkey(b, "n_groups");
            sbuf_addf(b, "%zu,", ls->n_groups);
            jkey(b, "n_obs");
            sbuf_addf(b, "%zu,", ls->n_obs);
            jnum(b, "mean", ls->mean);
            jnum(b, "sd", ls->sd);
            jclose(b, "},");
        }
        jclose(b, "],");
    }
    jstr(b, "data_hash", r->data_hash);
    jstr(b, "created_at", r->created_at);
    jclose(b, "}");
}

void fit_lrt_json(const fit_lrt *t, sbuf *b)
{
    sbuf_adds(b, "{");
    jnum(b, "chisq", t->chisq);
    jnum(b, "df", t->df);
    jnum(b, "p", t->p);
    jkey(b, "models");
    sbuf_adds(b, "[");
    for (int k = 0; k < 2; k++) {
        const fit_lrt_model *m = &t->models[k];
        sbuf_adds(b, "{");
        jstr(b, "name", m->name);
        jkey(b, "fit_id");
        sbuf_addf(b, "%lld,", m->fit_id);
        jstr(b, "view", m->view);
        jstr(b, "formula", m->formula);
        jstr(b, "model", m->model);
        jkey(b, "nobs");
        sbuf_addf(b, "%zu,", m->nobs);
        jkey(b, "npar");
        sbuf_addf(b, "%zu,", m->npar);
        jnum(b, "deviance", m->deviance);
        jnum(b, "loglik", m->loglik);
        jnum(b, "aic", m->aic);
        jnum(b, "bic", m->bic);
        jclose(b, "},");
    }
    jclose(b, "]");
    sbuf_adds(b, "}");
}
