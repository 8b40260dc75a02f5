/* infer.c - the inference of a fitted model; infer.h is the contract. */
#include "infer.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

__attribute__((format(printf, 3, 4))) static int ifail(stats_infer_error *err, int status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}

static int ddf_fail(int s, const char *what, stats_infer_error *err)
{
    int code = s == STATS_DDF_E_NOMEM ? STATS_INFER_E_NOMEM : s == STATS_DDF_E_TOO_LARGE ? STATS_INFER_E_UNSUPPORTED : STATS_INFER_E_DATA;
    return ifail(err, code, "%s: %s", what, stats_ddf_strerror(s));
}

static int design_code(int s)
{
    switch (s) {
    case STATS_DESIGN_E_NOMEM: return STATS_INFER_E_NOMEM;
    case STATS_DESIGN_E_NO_COLUMN: return STATS_INFER_E_NOTFOUND;
    case STATS_DESIGN_E_TOO_LARGE: return STATS_INFER_E_UNSUPPORTED;
    case STATS_DESIGN_E_AT: return STATS_INFER_E_USAGE;
    default: return STATS_INFER_E_DATA;
    }
}

static int cb_devfun(void *ctx, const double *varpar, double *dev) { return stats_lmm_devfun_varpar(ctx, varpar, dev); }
static int cb_vcov(void *ctx, const double *varpar, double *vcov) { return stats_lmm_vcov_varpar(ctx, varpar, vcov); }

/* What the df methods need, built once per fit. */
struct stats_infer {
    const stats_lmm_fit *fit;        /* NULL for a linear model */
    const stats_lm_fit *lm;          /* the linear model, else NULL */
    const double *beta, *vcov; /* of either */
    double sigma2, lm_df;      /* lm: residual variance and df */
    const stats_design *d;
    const stats_formula *f;
    size_t p, nterms;
    double *varpar;
    stats_ddf_reterm *reterms;
    stats_ddf_model model;
    stats_ddf_term *terms;           /* nterms + 1: [0] the intercept (possibly without coefficients) */
    size_t **coef;
    const char ***vars;
    size_t neff;
    stats_ddf_reffect *eff;
    size_t *effcols;
    const char ***effvars;
    double *term_df;           /* containment df per terms[] entry */
    stats_ddf_satt *satt;
    stats_ddf_kr *kr;
};

void stats_infer_free(stats_infer *ic)
{
    if (!ic)
        return;
    for (size_t t = 0; ic->terms && ic->coef && ic->vars && t <= ic->nterms; t++) {
        free(ic->coef[t]);
        free((void *)ic->vars[t]);
    }
    free(ic->coef);
    free(ic->vars);
    free(ic->terms);
    for (size_t e = 0; ic->effvars && e < ic->neff; e++)
        free((void *)ic->effvars[e]);
    free(ic->effvars);
    free(ic->eff);
    free(ic->effcols);
    free(ic->term_df);
    free(ic->varpar);
    free(ic->reterms);
    stats_ddf_satt_free(ic->satt);
    stats_ddf_kr_free(ic->kr);
    free(ic);
}

/* The formula term whose label is `label`, or NULL. */
static const stats_formula_term *find_term(const stats_formula_terms *ts, const char *label)
{
    for (size_t i = 0; i < ts->nterms; i++)
        if (strcmp(ts->terms[i].label, label) == 0)
            return &ts->terms[i];
    return NULL;
}

static const char *var_name(const stats_formula *f, size_t v)
{
    return f->vars[v].kind == STATS_FORMULA_VAR_EXPR ? f->vars[v].label : f->vars[v].column;
}

/* SAS random effects for containment: one per Z column of every term, each made of the
 * grouping columns plus (for a slope) the variables of the lhs term it comes from. */
static int build_effects(stats_infer *ic, stats_infer_error *err)
{
    const stats_formula *f = ic->f;
    size_t nre = stats_lmm_nre(ic->fit), total = 0;
    for (size_t r = 0; r < nre; r++)
        total += stats_lmm_re_k(ic->fit, r);
    ic->eff = calloc(total ? total : 1, sizeof *ic->eff);
    ic->effcols = calloc(total ? total : 1, sizeof *ic->effcols);
    ic->effvars = calloc(total ? total : 1, sizeof *ic->effvars);
    char *used = calloc(f->nranef ? f->nranef : 1, 1);
    size_t *rank = calloc(total ? total : 1, sizeof *rank);
    if (!ic->eff || !ic->effcols || !ic->effvars || !used || !rank) {
        free(used);
        free(rank);
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    }
    for (size_t r = 0; r < nre; r++) {
        /* The bar this design term came from: same grouping, not yet matched, lme4 keeps order. */
        const stats_formula_ranef *fr = NULL;
        size_t fi = 0;
        for (size_t i = 0; i < f->nranef && !fr; i++)
            if (!used[i] && strcmp(f->ranef[i].group_label, stats_lmm_re_group(ic->fit, r)) == 0) {
                int intercept_first = strcmp(stats_lmm_re_colname(ic->fit, r, 0), "(Intercept)") == 0;
                if (intercept_first == (f->ranef[i].lhs.intercept != 0)) {
                    fr = &f->ranef[i];
                    fi = i;
                }
            }
        if (!fr) {
            free(used);
            free(rank);
            return ifail(err, STATS_INFER_E_UNSUPPORTED, "containment df: cannot match random term %s to the formula",
                           stats_lmm_re_name(ic->fit, r));
        }
        used[fi] = 1;
        for (size_t j = 0; j < stats_lmm_re_k(ic->fit, r); j++) {
            const char *cn = stats_lmm_re_colname(ic->fit, r, j);
            const stats_formula_term *lt = NULL;
            if (strcmp(cn, "(Intercept)") != 0) {
                lt = find_term(&fr->lhs, cn);
                for (size_t t = 0; !lt && t < fr->lhs.nterms; t++)
                    if (strncmp(cn, fr->lhs.terms[t].label, strlen(fr->lhs.terms[t].label)) == 0)
                        lt = &fr->lhs.terms[t];
            }
            size_t nv = fr->ngroup + (lt ? lt->nvars : 0);
            const char **vars = malloc(nv * sizeof *vars);
            if (!vars) {
                free(used);
                free(rank);
                return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
            }
            size_t at = 0;
            for (size_t v = 0; lt && v < lt->nvars; v++)
                vars[at++] = var_name(f, lt->var[v]);
            for (size_t g = 0; g < fr->ngroup; g++)
                vars[at++] = fr->group[g];
            size_t e = ic->neff++;
            ic->effcols[e] = j;
            ic->effvars[e] = vars;
            ic->eff[e] = (stats_ddf_reffect){.term = r, .ncols = 1, .cols = &ic->effcols[e], .nvars = nv, .vars = vars};
            rank[e] = fi * STATS_LMM_MAX_TERM_COLUMNS + j;
        }
    }
    /* Fewer variables first, then formula order (stats_ddf_contain takes the effects in order). */
    for (size_t a = 1; a < ic->neff; a++)
        for (size_t b = a; b > 0; b--) {
            stats_ddf_reffect *x = &ic->eff[b - 1], *y = &ic->eff[b];
            if (x->nvars < y->nvars || (x->nvars == y->nvars && rank[b - 1] <= rank[b]))
                break;
            stats_ddf_reffect te = *x;
            *x = *y;
            *y = te;
            size_t tr = rank[b - 1];
            rank[b - 1] = rank[b];
            rank[b] = tr;
        }
    free(used);
    free(rank);
    return STATS_INFER_OK;
}

/* The terms of the design with their coefficients and variables (ic->d, f and p set). */
static int stats_infer_terms(stats_infer *ic, const stats_formula *f, stats_infer_error *err)
{
    ic->nterms = stats_design_nterms(ic->d);
    ic->terms = calloc(ic->nterms + 1, sizeof *ic->terms);
    ic->coef = calloc(ic->nterms + 1, sizeof *ic->coef);
    ic->vars = calloc(ic->nterms + 1, sizeof *ic->vars);
    ic->term_df = calloc(ic->nterms + 1, sizeof *ic->term_df);
    if (!ic->terms || !ic->coef || !ic->vars || !ic->term_df)
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    /* terms[0] is the intercept; terms[t + 1] the design's term t with its coefficients. */
    for (size_t t = 0; t <= ic->nterms; t++) {
        size_t nc = 0;
        ic->coef[t] = malloc((ic->p ? ic->p : 1) * sizeof **ic->coef);
        if (!ic->coef[t])
            return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
        for (size_t j = 0; j < ic->p; j++)
            if (stats_design_col_term(ic->d, j) == t)
                ic->coef[t][nc++] = j;
        const char *label = t ? stats_design_term_label(ic->d, t - 1) : "(Intercept)";
        const stats_formula_term *ft = t ? find_term(&f->fixed, label) : NULL;
        size_t nv = ft ? ft->nvars : 0;
        ic->vars[t] = malloc((nv ? nv : 1) * sizeof **ic->vars);
        if (!ic->vars[t])
            return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
        for (size_t v = 0; v < nv; v++)
            ic->vars[t][v] = var_name(f, ft->var[v]);
        ic->terms[t] = (stats_ddf_term){.name = label, .ncoef = nc, .coef = ic->coef[t], .nvars = nv, .vars = ic->vars[t]};
    }
    return STATS_INFER_OK;
}

/* A linear model's inference: every t and F test on the residual df. */
static int init_lm(stats_infer *ic, const stats_lm_fit *lm, const stats_formula *f, stats_infer_error *err)
{
    ic->lm = lm;
    ic->f = f;
    ic->d = stats_lm_design(lm);
    ic->p = stats_lm_p(lm);
    ic->beta = stats_lm_beta(lm);
    ic->vcov = stats_lm_vcov(lm);
    ic->sigma2 = stats_lm_sigma(lm) * stats_lm_sigma(lm);
    ic->lm_df = stats_lm_df_resid(lm);
    return stats_infer_terms(ic, f, err);
}

static int init_lmm(stats_infer *ic, const stats_lmm_fit *fit, const stats_formula *f, stats_infer_method method, stats_infer_error *err)
{
    ic->fit = fit;
    ic->f = f;
    ic->d = stats_lmm_design(fit);
    ic->p = stats_lmm_p(fit);
    ic->beta = stats_lmm_beta(fit);
    ic->vcov = stats_lmm_vcov(fit);
    ic->sigma2 = stats_lmm_sigma2(fit);
    int rc = stats_infer_terms(ic, f, err);
    if (rc)
        return rc;
    size_t nvp = stats_lmm_nvarpar(fit), nre = stats_lmm_nre(fit);
    ic->varpar = malloc(nvp * sizeof *ic->varpar);
    ic->reterms = calloc(nre ? nre : 1, sizeof *ic->reterms);
    if (!ic->varpar || !ic->reterms)
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    if (stats_lmm_varpar(fit, ic->varpar) != STATS_LMM_OK)
        return ifail(err, STATS_INFER_E_DATA, "the fit has no variance parameters");
    for (size_t r = 0; r < nre; r++)
        ic->reterms[r] = (stats_ddf_reterm){.k = stats_lmm_re_k(fit, r), .ngroups = stats_lmm_re_nlevels(fit, r),
                                      .level = stats_lmm_re_index(fit, r), .z = stats_lmm_re_Z(fit, r),
                                      .sigma = stats_lmm_re_sigma(fit, r)};
    ic->model = (stats_ddf_model){.n = stats_lmm_n(fit), .p = ic->p, .x = stats_lmm_X(fit), .beta = stats_lmm_beta(fit),
                            .vcov = stats_lmm_vcov(fit), .reml = stats_lmm_reml(fit), .sigma2 = stats_lmm_sigma2(fit),
                            .nvarpar = nvp, .varpar = ic->varpar, .devfun_vp = cb_devfun,
                            .vcov_vp = cb_vcov, .ctx = (void *)fit, .nterms = nre, .terms = ic->reterms};
    int s = stats_ddf_satt_alloc(&ic->model, &ic->satt);
    if (s)
        return ddf_fail(s, "Satterthwaite df", err);
    if (method == STATS_INFER_KENWARD_ROGER && (s = stats_ddf_kr_alloc(&ic->model, &ic->kr)))
        return ddf_fail(s, "Kenward-Roger df", err);
    if (method == STATS_INFER_CONTAINMENT) {
        rc = build_effects(ic, err);
        if (rc)
            return rc;
        if ((s = stats_ddf_contain(&ic->model, ic->nterms + 1, ic->terms, ic->neff, ic->eff, ic->term_df)))
            return ddf_fail(s, "containment df", err);
    }
    return STATS_INFER_OK;
}

/* Number of levels of a fixed factor variable (R label), or 0 when it is numeric. */
static size_t factor_levels(const stats_design *d, const char *label)
{
    size_t nl = 0;
    return stats_design_ref_grid_size(d, label, &nl) == STATS_DESIGN_OK ? nl : 0;
}

/* Splits a design column name at ":" into nparts parts (start, len); -1 when the count
 * does not match. */
static int split_colname(const char *name, size_t nparts, const char **start, size_t *len)
{
    size_t k = 0;
    const char *p = name;
    while (k < nparts) {
        const char *e = strchr(p, ':');
        if (!e || k == nparts - 1)
            e = p + strlen(p);
        start[k] = p;
        len[k] = (size_t)(e - p);
        k++;
        if (!*e)
            break;
        p = e + 1;
    }
    return k == nparts ? 0 : -1;
}

/* lmerTest's Type III hypothesis of term tt (index into ic->terms) with treatment contrasts,
 * q x p row-major into L (zeroed by the caller): one row per coefficient of the term, plus,
 * for every higher-order term that adds only factors to it, that term's coefficients
 * averaged over the added factors' levels (the reference level contributes zero).  So a
 * covariate in an interaction with a factor is tested at its slope averaged over the factor
 * (cake: temp in recipe * temp), while a factor in an interaction with a covariate is tested
 * at covariate = 0 (the covariate is not averaged, as lmerTest does). */
static void anova_L(const stats_infer *ic, size_t tt, double *L)
{
    const stats_ddf_term *term = &ic->terms[tt];
    size_t p = ic->p;
    for (size_t i = 0; i < term->ncoef; i++)
        L[i * p + term->coef[i]] = 1;
    const stats_formula_term *ft = find_term(&ic->f->fixed, term->name);
    if (!ft)
        return;
    for (size_t h = 1; h <= ic->nterms; h++) {
        const stats_formula_term *fh = find_term(&ic->f->fixed, ic->terms[h].name);
        if (h == tt || !fh || (fh->mask & ft->mask) != ft->mask || fh->mask == ft->mask ||
            fh->nvars > STATS_LMM_MAX_TERM_COLUMNS)
            continue;
        double weight = 1;
        for (size_t v = 0; v < fh->nvars; v++) {
            if (ft->mask & ((uint64_t)1 << fh->var[v]))
                continue;
            size_t nl = factor_levels(ic->d, ic->f->vars[fh->var[v]].label);
            weight = nl ? weight / (double)nl : 0;
        }
        if (weight == 0)
            continue;
        for (size_t c = 0; c < ic->terms[h].ncoef; c++) {
            size_t jh = ic->terms[h].coef[c];
            const char *start[STATS_LMM_MAX_TERM_COLUMNS];
            size_t len[STATS_LMM_MAX_TERM_COLUMNS];
            if (split_colname(stats_design_colname(ic->d, jh), fh->nvars, start, len))
                continue;
            /* The name of the lower-order column this one refines: the parts of tt's variables. */
            char want[512];
            size_t at = 0;
            for (size_t v = 0; v < fh->nvars; v++)
                if (ft->mask & ((uint64_t)1 << fh->var[v])) {
                    if (at && at < sizeof want - 1)
                        want[at++] = ':';
                    size_t n = len[v] < sizeof want - 1 - at ? len[v] : sizeof want - 1 - at;
                    memcpy(want + at, start[v], n);
                    at += n;
                }
            want[at] = '\0';
            for (size_t i = 0; i < term->ncoef; i++)
                if (strcmp(stats_design_colname(ic->d, term->coef[i]), want) == 0)
                    L[i * p + jh] += weight;
        }
    }
}

/* t test of l'beta by the given method (containment: on contain_df). */
static int method_contrast(const stats_infer *ic, stats_infer_method method, const double *l, double contain_df, stats_ddf_ttest *t)
{
    if (ic->lm)
        return stats_ddf_wald_contrast(ic->p, ic->beta, ic->vcov, l, ic->lm_df, t);
    switch (method) {
    case STATS_INFER_KENWARD_ROGER: return stats_ddf_kr_contrast(ic->kr, l, t);
    case STATS_INFER_CONTAINMENT:
        return stats_ddf_wald_contrast(ic->p, ic->beta, ic->vcov, l, contain_df, t);
    default: return stats_ddf_satt_contrast(ic->satt, l, t);
    }
}

/* The term index (into ic->terms) of a main-effect factor label, or 0. */
static size_t term_of_label(const stats_infer *ic, const char *label)
{
    for (size_t t = 1; t <= ic->nterms; t++)
        if (strcmp(ic->terms[t].name, label) == 0)
            return t;
    return 0;
}

/* The df of a contrast by a fit's method, as a stats_contrast_df_fn. */
typedef struct method_df {
    const stats_infer *ic;
    stats_infer_method method;
    double contain_df;
} method_df;

static int method_df_fn(void *ctx, const double *l, double *df)
{
    const method_df *m = ctx;
    if (m->ic->lm) {
        (void)l;
        *df = m->ic->lm_df;
        return 0;
    }
    switch (m->method) {
    case STATS_INFER_KENWARD_ROGER: return stats_ddf_kr_df(m->ic->kr, l, df);
    case STATS_INFER_CONTAINMENT: *df = m->contain_df; return 0;
    default: return stats_ddf_satt_df(m->ic->satt, l, df);
    }
}


/* ---- the contract ----------------------------------------------------------------------- */

int stats_infer_alloc_lmm(const stats_lmm_fit *fit, const stats_formula *f, stats_infer_method extra, stats_infer **out, stats_infer_error *err)
{
    if (!fit || !f || !out || (unsigned)extra >= STATS_INFER_METHOD_COUNT)
        return ifail(err, STATS_INFER_E_DATA, "inference: no fit, formula or method");
    stats_infer *ic = calloc(1, sizeof *ic);
    if (!ic)
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    int rc = init_lmm(ic, fit, f, extra, err);
    if (rc) {
        stats_infer_free(ic);
        return rc;
    }
    *out = ic;
    return STATS_INFER_OK;
}

int stats_infer_alloc_lm(const stats_lm_fit *lm, const stats_formula *f, stats_infer **out, stats_infer_error *err)
{
    if (!lm || !f || !out)
        return ifail(err, STATS_INFER_E_DATA, "inference: no fit or formula");
    stats_infer *ic = calloc(1, sizeof *ic);
    if (!ic)
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    int rc = init_lm(ic, lm, f, err);
    if (rc) {
        stats_infer_free(ic);
        return rc;
    }
    *out = ic;
    return STATS_INFER_OK;
}

size_t stats_infer_nterms(const stats_infer *ic) { return ic->nterms; }

const char *stats_infer_term_label(const stats_infer *ic, size_t t) { return t < ic->nterms ? ic->terms[t + 1].name : NULL; }

void stats_infer_factors(const stats_infer *ic, const char **out, size_t *n)
{
    *n = 0;
    for (size_t t = 0; t < ic->nterms; t++) {
        const char *label = stats_design_term_label(ic->d, t);
        const stats_formula_term *ft = find_term(&ic->f->fixed, label);
        size_t nl;
        if (ft && ft->nvars == 1 && stats_design_ref_grid_size(ic->d, label, &nl) == STATS_DESIGN_OK && nl >= 2)
            out[(*n)++] = label;
    }
}

int stats_infer_coef(const stats_infer *ic, stats_infer_method method, size_t j, stats_ddf_ttest *out, stats_infer_error *err)
{
    if (j >= ic->p)
        return ifail(err, STATS_INFER_E_DATA, "fixed-effect t test: no coefficient %zu", j);
    double *l = calloc(ic->p, sizeof *l);
    if (!l)
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    l[j] = 1;
    int s = method_contrast(ic, method, l, ic->term_df[stats_design_col_term(ic->d, j)], out);
    free(l);
    return s ? ddf_fail(s, "fixed-effect t test", err) : STATS_INFER_OK;
}

int stats_infer_contrast(const stats_infer *ic, const double *l, const char *what, stats_ddf_ttest *out, stats_infer_error *err)
{
    int s = method_contrast(ic, STATS_INFER_SATTERTHWAITE, l, NAN, out);
    return s ? ddf_fail(s, what, err) : STATS_INFER_OK;
}

int stats_infer_anova(const stats_infer *ic, stats_infer_method method, size_t t, stats_ddf_ftest *out, stats_infer_error *err)
{
    if (t >= ic->nterms)
        return ifail(err, STATS_INFER_E_DATA, "Type III test: no term %zu", t);
    const stats_ddf_term *term = &ic->terms[t + 1];
    size_t q = term->ncoef, p = ic->p;
    double *L = calloc((q ? q : 1) * p, sizeof *L);
    if (!L)
        return ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    anova_L(ic, t + 1, L);
    int s;
    if (ic->lm)
        s = stats_ddf_wald_ftest(p, ic->beta, ic->vcov, L, q, ic->lm_df, ic->sigma2, out);
    else if (method == STATS_INFER_KENWARD_ROGER)
        s = stats_ddf_kr_ftest(ic->kr, L, q, out);
    else if (method == STATS_INFER_CONTAINMENT)
        s = stats_ddf_wald_ftest(p, ic->beta, ic->vcov, L, q, ic->term_df[t + 1], ic->sigma2, out);
    else
        s = stats_ddf_satt_ftest(ic->satt, L, q, out);
    free(L);
    return s ? ddf_fail(s, "Type III test", err) : STATS_INFER_OK;
}

int stats_infer_emmeans(const stats_infer *ic, stats_infer_method method, const char *factor, const stats_design_at *at, size_t nat,
                  double conf_level, stats_contrast_adjust adjust, stats_contrast_set **out, stats_infer_error *err)
{
    size_t nl = 0, p = ic->p;
    if (stats_design_ref_grid_size(ic->d, factor, &nl) != STATS_DESIGN_OK || nl < 2)
        return ifail(err, STATS_INFER_E_DATA, "no reference grid for %s", factor);
    method_df md = {ic, method, ic->term_df[term_of_label(ic, factor)]};
    double *L = malloc(nl * p * sizeof *L);
    const char **levels = calloc(nl, sizeof *levels);
    int rc = STATS_INFER_OK, s;
    stats_design_error de;
    if (!L || !levels)
        rc = ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    else if ((s = stats_design_ref_grid_at(ic->d, factor, at, nat, L, &de)) != STATS_DESIGN_OK)
        rc = ifail(err, design_code(s), "reference grid of %s: %s", factor, de.msg);
    for (size_t i = 0; !rc && i < nl; i++)
        levels[i] = stats_design_factor_level(ic->d, factor, i);
    if (!rc) {
        stats_contrast_input in = {.nlevels = nl, .p = p, .grid = L, .levels = levels, .beta = ic->beta,
                             .vcov = method == STATS_INFER_KENWARD_ROGER && !ic->lm ? stats_ddf_kr_vcov_adj(ic->kr) : ic->vcov,
                             .df = method_df_fn, .df_ctx = &md, .conf_level = conf_level, .adjust = adjust};
        if ((s = stats_contrast_compute(&in, out)))
            rc = ifail(err, s == STATS_CONTRAST_E_NOMEM ? STATS_INFER_E_NOMEM : STATS_INFER_E_DATA, "emmeans of %s: %s", factor,
                       stats_contrast_strerror(s));
    }
    free(L);
    free(levels);
    return rc;
}

int stats_infer_trend(const stats_infer *ic, const char *var, const char *factor, const stats_design_at *at, size_t nat,
                double conf_level, stats_infer_trend_row *rows, size_t maxrows, size_t *nrows, stats_infer_error *err)
{
    size_t p = ic->p, nl = 1;
    *nrows = 0;
    if (factor && stats_design_ref_grid_size(ic->d, factor, &nl) != STATS_DESIGN_OK)
        return STATS_INFER_OK;
    if (nl > maxrows)
        return ifail(err, STATS_INFER_E_DATA, "trend of %s: more levels than rows", var);
    stats_design_at *a = malloc((nat + 1) * sizeof *a);
    double *L0 = malloc(nl * p * sizeof *L0), *L1 = malloc(nl * p * sizeof *L1);
    int rc = a && L0 && L1 ? STATS_INFER_OK : ifail(err, STATS_INFER_E_NOMEM, "out of memory");
    size_t n_at = 0;
    for (size_t k = 0; !rc && k < nat; k++)
        if (strcmp(at[k].name, var) != 0)
            a[n_at++] = at[k];
    if (!rc) {
        stats_design_error de;
        a[n_at] = (stats_design_at){var, 0};
        int s = stats_design_ref_grid_at(ic->d, factor, a, n_at + 1, L0, &de);
        if (!s) {
            a[n_at].value = 1;
            s = stats_design_ref_grid_at(ic->d, factor, a, n_at + 1, L1, &de);
        }
        if (s)
            rc = ifail(err, design_code(s), "--trend %s: %s", var, de.msg);
    }
    for (size_t i = 0; !rc && i < nl; i++) {
        for (size_t j = 0; j < p; j++)
            L1[i * p + j] -= L0[i * p + j];
        stats_ddf_ttest t;
        if ((rc = stats_infer_contrast(ic, L1 + i * p, "trend", &t, err)))
            break;
        double q = stats_ddf_qt(0.5 + conf_level / 2, t.df);
        rows[i] = (stats_infer_trend_row){.estimate = t.estimate, .se = t.se, .df = t.df, .t = t.t, .p = t.p,
                                    .lower = t.estimate - q * t.se, .upper = t.estimate + q * t.se};
        *nrows = i + 1;
    }
    free(a);
    free(L0);
    free(L1);
    return rc;
}
