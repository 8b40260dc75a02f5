/* design.c - model frame to X, Z blocks, R column names and reference grids (MODEL.md
 * section 9; R's model.matrix coding rules and lme4's mkReTrms term order, as design.h
 * describes).
 *
 * Every formula variable is resolved once into either n numeric values or n level codes;
 * rows of X (and of each term's Z) are then Kronecker products of per-variable vectors
 * (a value, a treatment-contrast indicator or a full indicator), the first variable of an
 * interaction varying fastest, as R orders interaction columns.  The same row builder
 * serves the reference grid, so grid rows and data rows cannot disagree on coding.
 */
#include "stats/design.h"
#include "stats/bigmem.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const design_messages[STATS_DESIGN_STATUS_COUNT] = {
    [STATS_DESIGN_OK] = "success",
    [STATS_DESIGN_E_NOMEM] = "out of memory",
    [STATS_DESIGN_E_ARG] = "invalid argument",
    [STATS_DESIGN_E_EMPTY] = "no data rows",
    [STATS_DESIGN_E_NO_COLUMN] = "formula names a column that is not in the data",
    [STATS_DESIGN_E_OUTCOME_TEXT] = "outcome column is not numeric",
    [STATS_DESIGN_E_CONSTANT_OUTCOME] = "outcome is constant",
    [STATS_DESIGN_E_TEXT_IN_EXPR] = "text column used in an arithmetic expression",
    [STATS_DESIGN_E_NONFINITE] = "non-finite value in the data",
    [STATS_DESIGN_E_LEVEL] = "value not among the given factor levels",
    [STATS_DESIGN_E_RANK] = "fixed-effects design matrix is rank deficient",
    [STATS_DESIGN_E_ONE_LEVEL] = "factor with a single level",
    [STATS_DESIGN_E_TOO_MANY_LEVELS] = "random-effects term has at least as many coefficients as rows",
    [STATS_DESIGN_E_NOT_FACTOR] = "not a factor of the fixed effects",
    [STATS_DESIGN_E_TOO_LARGE] = "reference grid too large",
    [STATS_DESIGN_E_AT] = "a grid value names no plain numeric variable of the fixed effects",
};

const char *stats_design_strerror(int status)
{
    if (status < 0 || status >= STATS_DESIGN_STATUS_COUNT || !design_messages[status])
        return "unknown design status";
    return design_messages[status];
}

typedef enum coding { CODE_NUM, CODE_CONTR, CODE_FULL } coding;

typedef struct dvar {
    int categorical;
    int in_fixed;
    size_t nlevels;
    char **levels;
    size_t *code;  /* n level codes (categorical) */
    double *val;   /* n values (numeric) */
    double grid;   /* reference-grid value (numeric) */
    int plain;     /* a numeric column used as it is (not inside I(), within(), between()) */
    char **reads;  /* the columns a derived variable (I(), within(), between()) is made of */
    size_t nreads;
} dvar;

typedef struct dterm {
    uint64_t mask;
    size_t nvars;
    size_t *var;
    coding *code;
    size_t ncols;
} dterm;

typedef struct dlin {
    int intercept;
    size_t nterms;
    dterm *terms;
    size_t ncols;
    char **colnames;
    size_t *assign;
} dlin;

typedef struct dre {
    char *group;
    char *name;
    size_t nlevels;
    char **levels;
    size_t *index;
    dlin lin;
    double *Z;
} dre;

struct stats_design {
    size_t n, p;
    char *response;
    double *y;
    double *X;
    dlin fixed;
    size_t nterms;
    char **term_labels;
    size_t nvars;
    dvar *vars;
    char **var_labels;
    size_t nre;
    dre *re;
    size_t maxcols; /* widest term, for row scratch */
};

static int seterr(stats_design_error *err, int status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}

static void free_strv(char **v, size_t n)
{
    if (!v) return;
    for (size_t i = 0; i < n; i++) free(v[i]);
    free(v);
}

static const stats_design_column *find_col(const stats_design_frame *fr, const char *name)
{
    for (size_t c = 0; c < fr->ncol; c++)
        if (fr->cols[c].name && strcmp(fr->cols[c].name, name) == 0) return &fr->cols[c];
    return NULL;
}

/* ---- categorical encoding ------------------------------------------------------------ */

typedef struct srow { const char *s; size_t row; } srow;
typedef struct nrow { double v; size_t row; } nrow;
typedef struct krow { size_t key; size_t row; } krow;

static int cmp_srow(const void *a, const void *b)
{
    const srow *x = a, *y = b;
    int c = strcmp(x->s, y->s);
    if (c) return c;
    return x->row < y->row ? -1 : x->row > y->row;
}

static int cmp_nrow(const void *a, const void *b)
{
    const nrow *x = a, *y = b;
    if (x->v < y->v) return -1;
    if (x->v > y->v) return 1;
    return x->row < y->row ? -1 : x->row > y->row;
}

static int cmp_krow(const void *a, const void *b)
{
    const krow *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return x->row < y->row ? -1 : x->row > y->row;
}

/* Distinct strings by hashing (FNV-1a, open addressing), then only the distinct ones are
 * sorted: O(n + u log u) instead of sorting all n rows.  Fills code (n, sorted level
 * index) and *lab (*nu copies of the labels). */
static int encode_text(const stats_design_column *c, size_t n, size_t *code, char ***lab, size_t *nu,
                       stats_design_error *err)
{
    size_t cap = 64, used = 0;
    size_t *tab = malloc(cap * sizeof *tab);       /* slot -> unique index + 1, 0 = empty */
    const char **uniq = malloc(cap / 2 * sizeof *uniq);
    uint64_t *uh = malloc(cap / 2 * sizeof *uh);
    int rc = 0;
    if (!tab || !uniq || !uh) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto out;
    }
    memset(tab, 0, cap * sizeof *tab);
    for (size_t i = 0; i < n; i++) {
        const char *str = c->text[i];
        if (!str) {
            rc = seterr(err, STATS_DESIGN_E_ARG, "column '%s' row %zu has no value", c->name, i + 1);
            goto out;
        }
        /* The same pointer as the row before (pooled text, rows of one group together). */
        if (i > 0 && str == c->text[i - 1]) {
            code[i] = code[i - 1];
            continue;
        }
        uint64_t h = 1469598103934665603ULL;
        for (const unsigned char *q = (const unsigned char *)str; *q; q++) {
            h ^= *q;
            h *= 1099511628211ULL;
        }
        size_t slot = (size_t)h & (cap - 1);
        while (tab[slot] && !(uh[tab[slot] - 1] == h && (uniq[tab[slot] - 1] == str || strcmp(uniq[tab[slot] - 1], str) == 0)))
            slot = (slot + 1) & (cap - 1);
        if (!tab[slot]) {
            if (2 * (used + 1) > cap) {
                /* grow: rehash the distinct strings into a table twice the size */
                size_t ncap = 2 * cap;
                size_t *nt = calloc(ncap, sizeof *nt);
                const char **nu2 = realloc(uniq, ncap / 2 * sizeof *nu2);
                if (nu2) uniq = nu2;
                uint64_t *nh = realloc(uh, ncap / 2 * sizeof *nh);
                if (nh) uh = nh;
                if (!nt || !nu2 || !nh) {
                    free(nt);
                    rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
                    goto out;
                }
                for (size_t u = 0; u < used; u++) {
                    size_t sl = (size_t)uh[u] & (ncap - 1);
                    while (nt[sl]) sl = (sl + 1) & (ncap - 1);
                    nt[sl] = u + 1;
                }
                free(tab);
                tab = nt;
                cap = ncap;
                slot = (size_t)h & (cap - 1);
                while (tab[slot]) slot = (slot + 1) & (cap - 1);
            }
            uniq[used] = str;
            uh[used] = h;
            tab[slot] = ++used;
        }
        code[i] = tab[slot] - 1;
    }
    {
        /* sort the distinct strings; rank[] maps first-seen order to sort order */
        srow *sr = malloc((used ? used : 1) * sizeof *sr);
        size_t *rank = malloc((used ? used : 1) * sizeof *rank);
        char **l = calloc(used ? used : 1, sizeof *l);
        if (!sr || !rank || !l) {
            free(sr);
            free(rank);
            free(l);
            rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
            goto out;
        }
        for (size_t u = 0; u < used; u++) sr[u] = (srow){uniq[u], u};
        qsort(sr, used, sizeof *sr, cmp_srow);
        for (size_t u = 0; u < used; u++) {
            rank[sr[u].row] = u;
            if (!(l[u] = strdup(sr[u].s))) {
                free(sr);
                free(rank);
                free_strv(l, used);
                rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
                goto out;
            }
        }
        for (size_t i = 0; i < n; i++) code[i] = rank[code[i]];
        free(sr);
        free(rank);
        *lab = l;
        *nu = used;
    }
out:
    free(tab);
    free(uniq);
    free(uh);
    return rc;
}

/* Level codes for column c: *codes (n), *levels (*nlev labels), in sort order or the
 * column's own order, unused levels dropped. */
static int encode_column(const stats_design_column *c, size_t n, size_t **codes, char ***levels,
                         size_t *nlev, stats_design_error *err)
{
    *codes = NULL;
    *levels = NULL;
    *nlev = 0;
    size_t *code = stats_bigmem_alloc(n * sizeof *code);
    char **lab = NULL;
    size_t nu = 0;
    if (!code) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    if (c->type == STATS_DESIGN_TEXT) {
        int rc = encode_text(c, n, code, &lab, &nu, err);
        if (rc) {
            free(code);
            return rc;
        }
    } else {
        nrow *s = stats_bigmem_alloc(n * sizeof *s);
        if (!s) {
            free(code);
            return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        }
        for (size_t i = 0; i < n; i++) {
            if (!isfinite(c->num[i])) {
                free(s);
                free(code);
                return seterr(err, STATS_DESIGN_E_NONFINITE, "column '%s' row %zu is not finite",
                              c->name, i + 1);
            }
            s[i] = (nrow){c->num[i], i};
        }
        qsort(s, n, sizeof *s, cmp_nrow);
        for (size_t i = 0; i < n; i++) {
            if (i == 0 || s[i].v != s[i - 1].v) nu++;
            code[s[i].row] = nu - 1;
        }
        lab = calloc(nu ? nu : 1, sizeof *lab);
        if (lab) {
            size_t u = 0;
            for (size_t i = 0; i < n && lab; i++) {
                if (i == 0 || s[i].v != s[i - 1].v) {
                    char buf[40];
                    stats_formula_format_number(s[i].v, buf, sizeof buf);
                    if (!(lab[u++] = strdup(buf))) {
                        free_strv(lab, nu);
                        lab = NULL;
                    }
                }
            }
        }
        free(s);
    }
    if (!lab) {
        free(code);
        return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    }
    if (c->levels) {
        /* Map each sorted level to its place in the caller's order; keep used ones only. */
        size_t *pos = malloc((nu ? nu : 1) * sizeof *pos);
        char *used = calloc(c->nlevels ? c->nlevels : 1, 1);
        size_t *rank = malloc((c->nlevels ? c->nlevels : 1) * sizeof *rank);
        char **nlab = calloc(nu ? nu : 1, sizeof *nlab);
        if (!pos || !used || !rank || !nlab) {
            free(pos); free(used); free(rank); free(nlab);
            free_strv(lab, nu);
            free(code);
            return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        }
        /* Both lists sorted, then one merge: O(u + L log L), not O(u L). */
        srow *ov = malloc((c->nlevels ? c->nlevels : 1) * sizeof *ov);
        if (!ov) {
            free(pos); free(used); free(rank); free(nlab);
            free_strv(lab, nu);
            free(code);
            return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        }
        size_t nov = 0;
        for (size_t k = 0; k < c->nlevels; k++)
            if (c->levels[k]) ov[nov++] = (srow){c->levels[k], k};
        qsort(ov, nov, sizeof *ov, cmp_srow);
        for (size_t u = 0, j = 0; u < nu; u++) {
            while (j < nov && strcmp(ov[j].s, lab[u]) < 0) j++;
            if (j == nov || strcmp(ov[j].s, lab[u]) != 0) {
                seterr(err, STATS_DESIGN_E_LEVEL, "column '%s': value '%s' is not among its levels",
                       c->name, lab[u]);
                free(ov); free(pos); free(used); free(rank); free(nlab);
                free_strv(lab, nu);
                free(code);
                return STATS_DESIGN_E_LEVEL;
            }
            pos[u] = ov[j].row;
            used[ov[j].row] = 1;
        }
        free(ov);
        size_t r = 0;
        for (size_t k = 0; k < c->nlevels; k++) rank[k] = used[k] ? r++ : (size_t)-1;
        for (size_t u = 0; u < nu; u++) nlab[rank[pos[u]]] = lab[u];
        for (size_t i = 0; i < n; i++) code[i] = rank[pos[code[i]]];
        free(lab);
        lab = nlab;
        free(pos); free(used); free(rank);
    }
    *codes = code;
    *levels = lab;
    *nlev = nu;
    return 0;
}

/* ---- I() expressions ----------------------------------------------------------------- */

static double apply_op(stats_formula_expr_kind k, double a, double b)
{
    switch (k) {
    case STATS_FORMULA_EX_ADD: return a + b;
    case STATS_FORMULA_EX_SUB: return a - b;
    case STATS_FORMULA_EX_MUL: return a * b;
    case STATS_FORMULA_EX_DIV: return a / b;
    case STATS_FORMULA_EX_POW: return pow(a, b);
    case STATS_FORMULA_EX_NEG: return -a;
    default: return a;
    }
}

/* Evaluates e over all n rows into a new array (*out). */
static int eval_expr(const stats_formula_expr *e, const stats_design_frame *fr, double **out, stats_design_error *err)
{
    size_t n = fr->n;
    *out = NULL;
    double *r = stats_bigmem_alloc(n * sizeof *r);
    if (!r) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    if (e->kind == STATS_FORMULA_EX_NUMBER) {
        for (size_t i = 0; i < n; i++) r[i] = e->number;
    } else if (e->kind == STATS_FORMULA_EX_COLUMN) {
        const stats_design_column *c = find_col(fr, e->column);
        if (!c) {
            free(r);
            return seterr(err, STATS_DESIGN_E_NO_COLUMN, "no column '%s'", e->column);
        }
        if (c->type != STATS_DESIGN_NUMERIC) {
            free(r);
            return seterr(err, STATS_DESIGN_E_TEXT_IN_EXPR, "column '%s' is text, used inside I()",
                          e->column);
        }
        memcpy(r, c->num, n * sizeof *r);
    } else {
        double *a = NULL, *b = NULL;
        int rc = eval_expr(e->a, fr, &a, err);
        if (!rc && e->b) rc = eval_expr(e->b, fr, &b, err);
        if (rc) {
            free(a); free(b); free(r);
            return rc;
        }
        for (size_t i = 0; i < n; i++) r[i] = apply_op(e->kind, a[i], b ? b[i] : 0);
        free(a);
        free(b);
    }
    *out = r;
    return 0;
}

static double column_mean(const stats_design_column *c, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) s += c->num[i];
    return s / (double)n;
}

/* The expression at the column means (emmeans' reference grid holds columns at means). */
static double eval_at_means(const stats_formula_expr *e, const stats_design_frame *fr)
{
    switch (e->kind) {
    case STATS_FORMULA_EX_NUMBER: return e->number;
    case STATS_FORMULA_EX_COLUMN: return column_mean(find_col(fr, e->column), fr->n);
    default: {
        double a = eval_at_means(e->a, fr);
        double b = e->b ? eval_at_means(e->b, fr) : 0;
        return apply_op(e->kind, a, b);
    }
    }
}

/* ---- linear predictors: coding, names, rows ------------------------------------------ */

static void lin_free(dlin *l)
{
    for (size_t t = 0; t < l->nterms; t++) {
        free(l->terms[t].var);
        free(l->terms[t].code);
    }
    free(l->terms);
    free_strv(l->colnames, l->ncols);
    free(l->assign);
    memset(l, 0, sizeof *l);
}

/* R's TermCode: a factor is coded by contrasts when the term without it is empty or is
 * contained in a preceding term; without an intercept the first factor of the first term
 * that has one is coded by indicators. */
static int lin_setup(stats_design *d, dlin *l, const stats_formula_terms *ft, stats_design_error *err)
{
    l->intercept = ft->intercept;
    l->nterms = ft->nterms;
    l->terms = calloc(ft->nterms ? ft->nterms : 1, sizeof *l->terms);
    if (!l->terms) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    int first_factor_done = l->intercept;
    l->ncols = l->intercept ? 1 : 0;
    for (size_t t = 0; t < ft->nterms; t++) {
        const stats_formula_term *src = &ft->terms[t];
        dterm *dt = &l->terms[t];
        dt->mask = src->mask;
        dt->nvars = src->nvars;
        dt->var = malloc(src->nvars * sizeof *dt->var);
        dt->code = malloc(src->nvars * sizeof *dt->code);
        if (!dt->var || !dt->code) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        dt->ncols = 1;
        for (size_t k = 0; k < src->nvars; k++) {
            size_t v = src->var[k];
            dt->var[k] = v;
            const dvar *dv = &d->vars[v];
            if (!dv->categorical) {
                dt->code[k] = CODE_NUM;
                continue;
            }
            if (dv->nlevels < 2)
                return seterr(err, STATS_DESIGN_E_ONE_LEVEL, "factor '%s' has a single level ('%s')",
                              d->var_labels[v], dv->levels[0]);
            uint64_t rest = src->mask & ~((uint64_t)1 << v);
            int contr = rest == 0;
            for (size_t u = 0; u < t && !contr; u++)
                if ((rest & ~ft->terms[u].mask) == 0) contr = 1;
            if (!first_factor_done) {
                contr = 0;
                first_factor_done = 1;
            }
            dt->code[k] = contr ? CODE_CONTR : CODE_FULL;
        }
        for (size_t k = 0; k < dt->nvars; k++) {
            const dvar *dv = &d->vars[dt->var[k]];
            size_t w = dt->code[k] == CODE_NUM ? 1 : dt->code[k] == CODE_CONTR ? dv->nlevels - 1
                                                                                : dv->nlevels;
            dt->ncols *= w;
        }
        l->ncols += dt->ncols;
        if (dt->ncols > d->maxcols) d->maxcols = dt->ncols;
    }
    l->colnames = calloc(l->ncols ? l->ncols : 1, sizeof *l->colnames);
    l->assign = calloc(l->ncols ? l->ncols : 1, sizeof *l->assign);
    if (!l->colnames || !l->assign) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    size_t j = 0;
    if (l->intercept) {
        if (!(l->colnames[j] = strdup("(Intercept)"))) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        l->assign[j++] = 0;
    }
    for (size_t t = 0; t < l->nterms; t++) {
        const dterm *dt = &l->terms[t];
        for (size_t c = 0; c < dt->ncols; c++, j++) {
            size_t rem = c, len = 1;
            char *name = NULL;
            /* Digit of each variable, first variable fastest. */
            for (size_t pass = 0; pass < 2; pass++) {
                size_t pos = 0;
                rem = c;
                for (size_t k = 0; k < dt->nvars; k++) {
                    size_t v = dt->var[k];
                    const dvar *dv = &d->vars[v];
                    const char *lv = "";
                    if (dt->code[k] != CODE_NUM) {
                        size_t w = dt->code[k] == CODE_CONTR ? dv->nlevels - 1 : dv->nlevels;
                        size_t dig = rem % w;
                        rem /= w;
                        lv = dv->levels[dt->code[k] == CODE_CONTR ? dig + 1 : dig];
                    }
                    size_t a = strlen(d->var_labels[v]), b = strlen(lv);
                    if (pass == 0) {
                        len += a + b + (k ? 1 : 0);
                    } else {
                        if (k) name[pos++] = ':';
                        memcpy(name + pos, d->var_labels[v], a);
                        memcpy(name + pos + a, lv, b);
                        pos += a + b;
                    }
                }
                if (pass == 0) {
                    name = malloc(len);
                    if (!name) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
                } else {
                    name[pos] = 0;
                }
            }
            l->colnames[j] = name;
            l->assign[j] = t + 1;
        }
    }
    return 0;
}

/* Writes the row of linear predictor l for variable values xv (numeric) and cv (codes),
 * or, when wv is not NULL, with categorical variable v given by level weights wv[v]. */
static void lin_row(const stats_design *d, const dlin *l, const double *xv, const size_t *cv,
                    double *out, double *scratch)
{
    size_t j = 0;
    if (l->intercept) out[j++] = 1.0;
    for (size_t t = 0; t < l->nterms; t++) {
        const dterm *dt = &l->terms[t];
        double *cur = out + j;
        if (dt->nvars == 1) {
            /* A main effect (most terms): the value, or the indicator row, without the
             * general product below; the same numbers. */
            size_t v = dt->var[0];
            if (dt->code[0] == CODE_NUM) {
                cur[0] = xv[v];
            } else {
                size_t w = dt->code[0] == CODE_CONTR ? d->vars[v].nlevels - 1 : d->vars[v].nlevels;
                size_t hot = dt->code[0] == CODE_CONTR ? cv[v] - 1 : cv[v]; /* wraps for the reference */
                for (size_t a = 0; a < w; a++) cur[a] = a == hot ? 1.0 : 0.0;
            }
            j += dt->ncols;
            continue;
        }
        size_t s = 1;
        cur[0] = 1.0;
        for (size_t k = 0; k < dt->nvars; k++) {
            size_t v = dt->var[k];
            const dvar *dv = &d->vars[v];
            if (dt->code[k] == CODE_NUM) {
                for (size_t c = 0; c < s; c++) cur[c] *= xv[v];
                continue;
            }
            size_t w = dt->code[k] == CODE_CONTR ? dv->nlevels - 1 : dv->nlevels;
            size_t hot = dt->code[k] == CODE_CONTR ? cv[v] - 1 : cv[v]; /* wraps for the reference */
            memcpy(scratch, cur, s * sizeof *cur);
            for (size_t a = 0; a < w; a++)
                for (size_t c = 0; c < s; c++) cur[c + s * a] = a == hot ? scratch[c] : 0.0;
            s *= w;
        }
        j += dt->ncols;
    }
}

/* ---- rank check ------------------------------------------------------------------------ */

/* Incremental Cholesky of the correlation form of X'X: a column whose pivot vanishes is a
 * combination of earlier ones, and the solve gives which. */
static int check_rank(const stats_design *d, stats_design_error *err)
{
    size_t n = d->n, p = d->p;
    if (p == 0) return 0;
    double *G = calloc(p * p, sizeof *G), *R = calloc(p * p, sizeof *R), *a = calloc(p, sizeof *a);
    int rc = 0;
    if (!G || !R || !a) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto out;
    }
    /* X'X, four rows per pass over the triangle; each element still takes its terms row
     * after row, in row order. */
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const double *x0 = d->X + i * p, *x1 = x0 + p, *x2 = x1 + p, *x3 = x2 + p;
        for (size_t j = 0; j < p; j++) {
            double a0 = x0[j], a1 = x1[j], a2 = x2[j], a3 = x3[j];
            double *Gj = G + j * p;
            for (size_t k = 0; k <= j; k++)
                Gj[k] = (((Gj[k] + a0 * x0[k]) + a1 * x1[k]) + a2 * x2[k]) + a3 * x3[k];
        }
    }
    for (; i < n; i++) {
        const double *x = d->X + i * p;
        for (size_t j = 0; j < p; j++)
            for (size_t k = 0; k <= j; k++) G[j * p + k] += x[j] * x[k];
    }
    for (size_t j = 0; j < p; j++) {
        if (!(G[j * p + j] > 0)) {
            rc = seterr(err, STATS_DESIGN_E_RANK, "rank-deficient design: column '%s' is all zero",
                        d->fixed.colnames[j]);
            goto out;
        }
    }
    /* R is lower triangular with R R' = scaled G. */
    for (size_t j = 0; j < p; j++) {
        for (size_t k = 0; k <= j; k++) {
            double s = G[j * p + k] / sqrt(G[j * p + j] * G[k * p + k]);
            for (size_t m = 0; m < k; m++) s -= R[j * p + m] * R[k * p + m];
            if (k < j) {
                R[j * p + k] = R[k * p + k] > 0 ? s / R[k * p + k] : 0;
            } else if (s < 1e-10) {
                /* coefficients: solve R_{<j}' a = r over the independent columns */
                for (size_t m = j; m-- > 0;) {
                    double t = R[m * p + m] > 0 ? R[j * p + m] : 0;
                    for (size_t q = m + 1; q < j; q++) t -= R[q * p + m] * a[q];
                    a[m] = R[m * p + m] > 0 ? t / R[m * p + m] : 0;
                }
                char list[200];
                size_t pos = 0;
                list[0] = 0;
                for (size_t m = 0; m < j; m++) {
                    if (fabs(a[m]) < 1e-6) continue;
                    int w = snprintf(list + pos, sizeof list - pos, "%s'%s'", pos ? ", " : "",
                                     d->fixed.colnames[m]);
                    if (w < 0 || (size_t)w >= sizeof list - pos) break;
                    pos += (size_t)w;
                }
                rc = seterr(err, STATS_DESIGN_E_RANK,
                            "rank-deficient design: column '%s' is a linear combination of %s",
                            d->fixed.colnames[j], pos ? list : "earlier columns");
                goto out;
            } else {
                R[j * p + j] = sqrt(s);
            }
        }
    }
out:
    free(G);
    free(R);
    free(a);
    return rc;
}

/* ---- building ------------------------------------------------------------------------- */

void stats_design_free(stats_design *d)
{
    if (!d) return;
    free(d->response);
    free(d->y);
    free(d->X);
    lin_free(&d->fixed);
    free_strv(d->term_labels, d->nterms);
    for (size_t v = 0; v < d->nvars; v++) {
        free_strv(d->vars[v].levels, d->vars[v].nlevels);
        free(d->vars[v].code);
        free(d->vars[v].val);
        free_strv(d->vars[v].reads, d->vars[v].nreads);
    }
    free(d->vars);
    free_strv(d->var_labels, d->nvars);
    for (size_t r = 0; r < d->nre; r++) {
        dre *e = &d->re[r];
        free(e->group);
        free(e->name);
        free_strv(e->levels, e->nlevels);
        free(e->index);
        lin_free(&e->lin);
        free(e->Z);
    }
    free(d->re);
    free(d);
}

/* within(x, g) or between(x, g) over the rows: the mean of x per level of g (summed in row
 * order), subtracted from x for within. */
static int decompose_column(const stats_formula_var *fv, const stats_design_column *x, const stats_design_frame *fr,
                            double **out, stats_design_error *err)
{
    size_t n = fr->n;
    if (x->type != STATS_DESIGN_NUMERIC)
        return seterr(err, STATS_DESIGN_E_TEXT_IN_EXPR, "%s: column '%s' is not numeric", fv->label, x->name);
    const stats_design_column *g = find_col(fr, fv->group);
    if (!g) return seterr(err, STATS_DESIGN_E_NO_COLUMN, "no column '%s'", fv->group);
    if ((g->type == STATS_DESIGN_NUMERIC && !g->num) || (g->type == STATS_DESIGN_TEXT && !g->text))
        return seterr(err, STATS_DESIGN_E_ARG, "column '%s' has no data", g->name);
    size_t *code = NULL, nlev = 0;
    char **levels = NULL;
    int rc = encode_column(g, n, &code, &levels, &nlev, err);
    if (rc) return rc;
    free_strv(levels, nlev);
    double *sum = calloc(nlev ? nlev : 1, sizeof *sum);
    size_t *cnt = calloc(nlev ? nlev : 1, sizeof *cnt);
    double *v = stats_bigmem_alloc((n ? n : 1) * sizeof *v);
    if (!sum || !cnt || !v) {
        free(sum); free(cnt); free(v); free(code);
        return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(x->num[i])) {
            free(sum); free(cnt); free(v); free(code);
            return seterr(err, STATS_DESIGN_E_NONFINITE, "column '%s' row %zu is not finite", x->name, i + 1);
        }
        sum[code[i]] += x->num[i];
        cnt[code[i]]++;
    }
    int within = fv->kind == STATS_FORMULA_VAR_WITHIN;
    for (size_t i = 0; i < n; i++) {
        double m = sum[code[i]] / (double)cnt[code[i]];
        v[i] = within ? x->num[i] - m : m;
    }
    free(sum);
    free(cnt);
    free(code);
    *out = v;
    return 0;
}

/* Appends the column names of expression e to dv->reads (cap entries at most). */
static int expr_reads(dvar *dv, const stats_formula_expr *e, size_t cap)
{
    if (!e) return 0;
    if (e->kind == STATS_FORMULA_EX_COLUMN) {
        if (dv->nreads >= cap || !(dv->reads[dv->nreads] = strdup(e->column))) return -1;
        dv->nreads++;
    }
    return expr_reads(dv, e->a, cap) || expr_reads(dv, e->b, cap);
}

static size_t expr_ncols(const stats_formula_expr *e)
{
    return e ? (e->kind == STATS_FORMULA_EX_COLUMN) + expr_ncols(e->a) + expr_ncols(e->b) : 0;
}

static int resolve_vars(stats_design *d, const stats_formula *f, const stats_design_frame *fr, stats_design_error *err)
{
    size_t n = fr->n;
    d->nvars = f->nvars;
    d->vars = calloc(f->nvars ? f->nvars : 1, sizeof *d->vars);
    d->var_labels = calloc(f->nvars ? f->nvars : 1, sizeof *d->var_labels);
    if (!d->vars || !d->var_labels) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    for (size_t v = 0; v < f->nvars; v++) {
        const stats_formula_var *fv = &f->vars[v];
        dvar *dv = &d->vars[v];
        if (!(d->var_labels[v] = strdup(fv->label))) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        if (fv->kind == STATS_FORMULA_VAR_EXPR || fv->kind == STATS_FORMULA_VAR_WITHIN || fv->kind == STATS_FORMULA_VAR_BETWEEN) {
            size_t cap = fv->kind == STATS_FORMULA_VAR_EXPR ? expr_ncols(fv->expr) : 2;
            if (!(dv->reads = calloc(cap ? cap : 1, sizeof *dv->reads)))
                return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
            int bad = fv->kind == STATS_FORMULA_VAR_EXPR ? expr_reads(dv, fv->expr, cap) : 0;
            if (fv->kind != STATS_FORMULA_VAR_EXPR) {
                dv->reads[0] = strdup(fv->column);
                dv->reads[1] = strdup(fv->group);
                dv->nreads = 2;
                bad = !dv->reads[0] || !dv->reads[1];
            }
            if (bad) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        }
        if (fv->kind == STATS_FORMULA_VAR_EXPR) {
            int rc = eval_expr(fv->expr, fr, &dv->val, err);
            if (rc) return rc;
            for (size_t i = 0; i < n; i++)
                if (!isfinite(dv->val[i]))
                    return seterr(err, STATS_DESIGN_E_NONFINITE, "%s is not finite at row %zu",
                                  fv->label, i + 1);
            dv->grid = eval_at_means(fv->expr, fr);
            continue;
        }
        const stats_design_column *c = find_col(fr, fv->column);
        if (!c) return seterr(err, STATS_DESIGN_E_NO_COLUMN, "no column '%s'", fv->column);
        if ((c->type == STATS_DESIGN_NUMERIC && !c->num) || (c->type == STATS_DESIGN_TEXT && !c->text))
            return seterr(err, STATS_DESIGN_E_ARG, "column '%s' has no data", c->name);
        if (fv->kind == STATS_FORMULA_VAR_WITHIN || fv->kind == STATS_FORMULA_VAR_BETWEEN) {
            int rc = decompose_column(fv, c, fr, &dv->val, err);
            if (rc) return rc;
            double m = 0;
            for (size_t i = 0; i < n; i++) m += dv->val[i];
            dv->grid = m / (double)n;
            continue;
        }
        if (fv->kind == STATS_FORMULA_VAR_FACTOR || c->type == STATS_DESIGN_TEXT) {
            dv->categorical = 1;
            int rc = encode_column(c, n, &dv->code, &dv->levels, &dv->nlevels, err);
            if (rc) return rc;
        } else {
            dv->val = stats_bigmem_alloc(n * sizeof *dv->val);
            if (!dv->val) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
            for (size_t i = 0; i < n; i++) {
                if (!isfinite(c->num[i]))
                    return seterr(err, STATS_DESIGN_E_NONFINITE, "column '%s' row %zu is not finite",
                                  c->name, i + 1);
                dv->val[i] = c->num[i];
            }
            dv->grid = column_mean(c, n);
            dv->plain = 1;
        }
    }
    return 0;
}

/* lin_matrix when every term of l is a main effect (most models): the rows lin_row would
 * write, made term by term over all rows (a value, or the indicator of the row's level). */
static int lin_main_effects(const stats_design *d, const dlin *l, double *M)
{
    size_t n = d->n, w = l->ncols, j = 0;
    for (size_t t = 0; t < l->nterms; t++)
        if (l->terms[t].nvars != 1) return 0;
    memset(M, 0, n * w * sizeof *M);
    if (l->intercept) {
        for (size_t i = 0; i < n; i++) M[i * w] = 1.0;
        j = 1;
    }
    for (size_t t = 0; t < l->nterms; t++) {
        const dterm *dt = &l->terms[t];
        const dvar *dv = &d->vars[dt->var[0]];
        double *col = M + j;
        if (dt->code[0] == CODE_NUM) {
            for (size_t i = 0; i < n; i++) col[i * w] = dv->val[i];
        } else {
            size_t lw = dt->code[0] == CODE_CONTR ? dv->nlevels - 1 : dv->nlevels;
            size_t shift = dt->code[0] == CODE_CONTR ? 1 : 0;
            for (size_t i = 0; i < n; i++) {
                size_t hot = dv->code[i] - shift; /* wraps for the reference level */
                if (hot < lw) col[i * w + hot] = 1.0;
            }
        }
        j += dt->ncols;
    }
    return 1;
}

/* Fills out (n x l->ncols) with the rows of l over the data. */
static int lin_matrix(const stats_design *d, const dlin *l, double **out, stats_design_error *err)
{
    size_t n = d->n, w = l->ncols, nv = d->nvars ? d->nvars : 1;
    double *M = stats_bigmem_alloc((n * w > 0 ? n * w : 1) * sizeof *M);
    if (M && n * w > 0 && lin_main_effects(d, l, M)) {
        *out = M;
        return 0;
    }
    double *xv = calloc(nv, sizeof *xv);
    size_t *cv = calloc(nv, sizeof *cv);
    double *scratch = malloc((d->maxcols ? d->maxcols : 1) * sizeof *scratch);
    if (!M || !xv || !cv || !scratch) {
        free(M); free(xv); free(cv); free(scratch);
        return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        for (size_t v = 0; v < d->nvars; v++) {
            if (d->vars[v].categorical) cv[v] = d->vars[v].code[i];
            else xv[v] = d->vars[v].val[i];
        }
        lin_row(d, l, xv, cv, M + i * w, scratch);
    }
    free(xv);
    free(cv);
    free(scratch);
    *out = M;
    return 0;
}

/* Grouping factor of bar r: interaction of its columns, first column slowest (R's `:`). */
static int build_group(stats_design *d, dre *e, const stats_formula_ranef *fr_re, const stats_design_frame *fr,
                       stats_design_error *err)
{
    size_t n = fr->n, m = fr_re->ngroup;
    size_t **codes = calloc(m, sizeof *codes);
    char ***labs = calloc(m, sizeof *labs);
    size_t *nl = calloc(m, sizeof *nl);
    krow *k = stats_bigmem_alloc(n * sizeof *k);
    int rc = 0;
    (void)d;
    if (!codes || !labs || !nl || !k) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto out;
    }
    for (size_t g = 0; g < m; g++) {
        const stats_design_column *c = find_col(fr, fr_re->group[g]);
        if (!c) {
            rc = seterr(err, STATS_DESIGN_E_NO_COLUMN, "no grouping column '%s'", fr_re->group[g]);
            goto out;
        }
        if ((c->type == STATS_DESIGN_NUMERIC && !c->num) || (c->type == STATS_DESIGN_TEXT && !c->text)) {
            rc = seterr(err, STATS_DESIGN_E_ARG, "column '%s' has no data", c->name);
            goto out;
        }
        if ((rc = encode_column(c, n, &codes[g], &labs[g], &nl[g], err))) goto out;
    }
    if (m == 1) {
        /* a single column: its codes are already the levels (sorted, unused dropped) */
        e->index = codes[0];
        e->levels = labs[0];
        e->nlevels = nl[0];
        codes[0] = NULL;
        labs[0] = NULL;
        nl[0] = 0;
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        size_t key = 0;
        for (size_t g = 0; g < m; g++) {
            if (nl[g] && key > (SIZE_MAX - codes[g][i]) / nl[g]) {
                rc = seterr(err, STATS_DESIGN_E_TOO_LARGE, "grouping '%s' has too many combinations",
                            fr_re->group_label);
                goto out;
            }
            key = key * nl[g] + codes[g][i];
        }
        k[i] = (krow){key, i};
    }
    qsort(k, n, sizeof *k, cmp_krow);
    e->index = stats_bigmem_alloc(n * sizeof *e->index);
    if (!e->index) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto out;
    }
    size_t nu = 0;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || k[i].key != k[i - 1].key) nu++;
        e->index[k[i].row] = nu - 1;
    }
    e->levels = calloc(nu ? nu : 1, sizeof *e->levels);
    if (!e->levels) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto out;
    }
    e->nlevels = nu;
    for (size_t i = 0, u = 0; i < n; i++) {
        if (i != 0 && k[i].key == k[i - 1].key) continue;
        size_t row = k[i].row, len = 1;
        for (size_t g = 0; g < m; g++) len += strlen(labs[g][codes[g][row]]) + 1;
        char *s = malloc(len);
        if (!s) {
            rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
            goto out;
        }
        s[0] = 0;
        for (size_t g = 0; g < m; g++) {
            if (g) strcat(s, ":");
            strcat(s, labs[g][codes[g][row]]);
        }
        e->levels[u++] = s;
    }
out:
    for (size_t g = 0; g < m && codes; g++) {
        free(codes[g]);
        if (labs) free_strv(labs[g], nl[g]);
    }
    free(codes);
    free(labs);
    free(nl);
    free(k);
    return rc;
}

int stats_design_build(const stats_formula *f, const stats_design_frame *fr, stats_design **out, stats_design_error *err)
{
    if (err) err->msg[0] = 0;
    if (!out) return STATS_DESIGN_E_ARG;
    *out = NULL;
    if (!f || !fr || (fr->ncol && !fr->cols)) return seterr(err, STATS_DESIGN_E_ARG, "NULL argument");
    if (fr->n == 0) return seterr(err, STATS_DESIGN_E_EMPTY, "no data rows");
    const stats_design_column *yc = find_col(fr, f->response);
    if (!yc) return seterr(err, STATS_DESIGN_E_NO_COLUMN, "no outcome column '%s'", f->response);
    if (yc->type != STATS_DESIGN_NUMERIC)
        return seterr(err, STATS_DESIGN_E_OUTCOME_TEXT, "outcome '%s' is a text column", f->response);
    if (!yc->num) return seterr(err, STATS_DESIGN_E_ARG, "column '%s' has no data", yc->name);
    size_t n = fr->n;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(yc->num[i]))
            return seterr(err, STATS_DESIGN_E_NONFINITE, "outcome '%s' row %zu is not finite",
                          f->response, i + 1);
    {
        size_t i = 1;
        while (i < n && yc->num[i] == yc->num[0]) i++;
        if (i == n)
            return seterr(err, STATS_DESIGN_E_CONSTANT_OUTCOME, "outcome '%s' is constant (%g)",
                          f->response, yc->num[0]);
    }
    stats_design *d = calloc(1, sizeof *d);
    if (!d) return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    int rc = 0;
    d->n = n;
    d->response = strdup(f->response);
    d->y = stats_bigmem_alloc(n * sizeof *d->y);
    if (!d->response || !d->y) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto fail;
    }
    memcpy(d->y, yc->num, n * sizeof *d->y);
    if ((rc = resolve_vars(d, f, fr, err))) goto fail;
    for (size_t t = 0; t < f->fixed.nterms; t++)
        for (size_t k = 0; k < f->fixed.terms[t].nvars; k++)
            d->vars[f->fixed.terms[t].var[k]].in_fixed = 1;
    if ((rc = lin_setup(d, &d->fixed, &f->fixed, err))) goto fail;
    d->p = d->fixed.ncols;
    d->nterms = f->fixed.nterms;
    d->term_labels = calloc(d->nterms ? d->nterms : 1, sizeof *d->term_labels);
    if (!d->term_labels) {
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto fail;
    }
    for (size_t t = 0; t < d->nterms; t++)
        if (!(d->term_labels[t] = strdup(f->fixed.terms[t].label))) {
            rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
            goto fail;
        }
    if ((rc = lin_matrix(d, &d->fixed, &d->X, err))) goto fail;
    if ((rc = check_rank(d, err))) goto fail;

    /* Random-effects terms, then lme4's order: if the level counts ever increase, the
     * terms are reordered by rev(order(nlevels)). */
    size_t nre = f->nranef;
    dre *tmp = calloc(nre ? nre : 1, sizeof *tmp);
    d->re = calloc(nre ? nre : 1, sizeof *d->re);
    if (!tmp || !d->re) {
        free(tmp);
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto fail;
    }
    for (size_t r = 0; r < nre; r++) {
        dre *e = &tmp[r];
        const stats_formula_ranef *fre = &f->ranef[r];
        if (!(e->group = strdup(fre->group_label))) rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        if (!rc) rc = build_group(d, e, fre, fr, err);
        if (!rc) rc = lin_setup(d, &e->lin, &fre->lhs, err);
        if (!rc) rc = lin_matrix(d, &e->lin, &e->Z, err);
        if (!rc && e->nlevels < 2)
            rc = seterr(err, STATS_DESIGN_E_ONE_LEVEL, "grouping factor '%s' has a single level ('%s')",
                        e->group, e->levels[0]);
        if (!rc && e->nlevels * e->lin.ncols >= n)
            rc = seterr(err, STATS_DESIGN_E_TOO_MANY_LEVELS,
                        "term (... | %s) has %zu coefficients for %zu rows", e->group,
                        e->nlevels * e->lin.ncols, n);
        if (rc) {
            /* hand everything built so far to d so stats_design_free releases it */
            for (size_t q = 0; q <= r; q++) d->re[q] = tmp[q];
            d->nre = r + 1;
            free(tmp);
            goto fail;
        }
    }
    size_t *ord = malloc((nre ? nre : 1) * sizeof *ord);
    if (!ord) {
        for (size_t q = 0; q < nre; q++) d->re[q] = tmp[q];
        d->nre = nre;
        free(tmp);
        rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
        goto fail;
    }
    for (size_t r = 0; r < nre; r++) ord[r] = r;
    int increases = 0;
    for (size_t r = 1; r < nre; r++)
        if (tmp[r].nlevels > tmp[r - 1].nlevels) increases = 1;
    if (increases) {
        /* stable ascending insertion sort, then reversed */
        for (size_t r = 1; r < nre; r++) {
            size_t v = ord[r], q = r;
            while (q > 0 && tmp[ord[q - 1]].nlevels > tmp[v].nlevels) {
                ord[q] = ord[q - 1];
                q--;
            }
            ord[q] = v;
        }
        for (size_t r = 0; r < nre / 2; r++) {
            size_t t = ord[r];
            ord[r] = ord[nre - 1 - r];
            ord[nre - 1 - r] = t;
        }
    }
    for (size_t r = 0; r < nre; r++) d->re[r] = tmp[ord[r]];
    d->nre = nre;
    free(tmp);
    free(ord);
    /* VarCorr names: a second term on the same factor is "g.1", a third "g.2" (make.unique). */
    for (size_t r = 0; r < nre; r++) {
        size_t dup = 0;
        for (size_t q = 0; q < r; q++)
            if (strcmp(d->re[q].group, d->re[r].group) == 0) dup++;
        size_t len = strlen(d->re[r].group) + 24;
        d->re[r].name = malloc(len);
        if (!d->re[r].name) {
            rc = seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
            goto fail;
        }
        if (dup) snprintf(d->re[r].name, len, "%s.%zu", d->re[r].group, dup);
        else snprintf(d->re[r].name, len, "%s", d->re[r].group);
    }
    *out = d;
    return 0;
fail:
    stats_design_free(d);
    return rc;
}

/* ---- accessors -------------------------------------------------------------------------- */

size_t stats_design_n(const stats_design *d) { return d->n; }
size_t stats_design_p(const stats_design *d) { return d->p; }
const char *stats_design_response(const stats_design *d) { return d->response; }
const double *stats_design_y(const stats_design *d) { return d->y; }
const double *stats_design_X(const stats_design *d) { return d->X; }
const char *stats_design_colname(const stats_design *d, size_t j) { return j < d->p ? d->fixed.colnames[j] : NULL; }
size_t stats_design_nterms(const stats_design *d) { return d->nterms; }
const char *stats_design_term_label(const stats_design *d, size_t t) { return t < d->nterms ? d->term_labels[t] : NULL; }
size_t stats_design_col_term(const stats_design *d, size_t j) { return j < d->p ? d->fixed.assign[j] : 0; }
int stats_design_has_intercept(const stats_design *d) { return d->fixed.intercept; }
size_t stats_design_nre(const stats_design *d) { return d->nre; }
const char *stats_design_re_group(const stats_design *d, size_t r) { return r < d->nre ? d->re[r].group : NULL; }
const char *stats_design_re_name(const stats_design *d, size_t r) { return r < d->nre ? d->re[r].name : NULL; }
size_t stats_design_re_nlevels(const stats_design *d, size_t r) { return r < d->nre ? d->re[r].nlevels : 0; }
const char *stats_design_re_level(const stats_design *d, size_t r, size_t l)
{
    return r < d->nre && l < d->re[r].nlevels ? d->re[r].levels[l] : NULL;
}
const size_t *stats_design_re_index(const stats_design *d, size_t r) { return r < d->nre ? d->re[r].index : NULL; }
size_t stats_design_re_k(const stats_design *d, size_t r) { return r < d->nre ? d->re[r].lin.ncols : 0; }
const double *stats_design_re_Z(const stats_design *d, size_t r) { return r < d->nre ? d->re[r].Z : NULL; }
const char *stats_design_re_colname(const stats_design *d, size_t r, size_t j)
{
    return r < d->nre && j < d->re[r].lin.ncols ? d->re[r].lin.colnames[j] : NULL;
}

/* ---- reference grid ---------------------------------------------------------------------- */

static const dvar *find_factor(const stats_design *d, const char *factor, size_t *vi)
{
    if (!factor) return NULL;
    for (size_t v = 0; v < d->nvars; v++) {
        if (d->vars[v].categorical && d->vars[v].in_fixed && strcmp(d->var_labels[v], factor) == 0) {
            *vi = v;
            return &d->vars[v];
        }
    }
    return NULL;
}

int stats_design_ref_grid_size(const stats_design *d, const char *factor, size_t *nlevels)
{
    size_t v;
    if (!d || !nlevels) return STATS_DESIGN_E_ARG;
    const dvar *dv = find_factor(d, factor, &v);
    if (!dv) return STATS_DESIGN_E_NOT_FACTOR;
    *nlevels = dv->nlevels;
    return 0;
}

const char *stats_design_factor_level(const stats_design *d, const char *factor, size_t i)
{
    size_t v;
    const dvar *dv = d ? find_factor(d, factor, &v) : NULL;
    return dv && i < dv->nlevels ? dv->levels[i] : NULL;
}

int stats_design_ref_grid(const stats_design *d, const char *factor, double *L, stats_design_error *err)
{
    if (err) err->msg[0] = 0;
    if (!d || !L) return seterr(err, STATS_DESIGN_E_ARG, "NULL argument");
    size_t target;
    if (!find_factor(d, factor, &target))
        return seterr(err, STATS_DESIGN_E_NOT_FACTOR, "'%s' is not a factor of the fixed effects",
                      factor ? factor : "(null)");
    return stats_design_ref_grid_at(d, factor, NULL, 0, L, err);
}

int stats_design_ref_grid_at(const stats_design *d, const char *factor, const stats_design_at *at, size_t nat, double *L,
                       stats_design_error *err)
{
    if (err) err->msg[0] = 0;
    if (!d || !L || (nat && !at)) return seterr(err, STATS_DESIGN_E_ARG, "NULL argument");
    size_t target = 0;
    const dvar *tv = NULL;
    if (factor && !(tv = find_factor(d, factor, &target)))
        return seterr(err, STATS_DESIGN_E_NOT_FACTOR, "'%s' is not a factor of the fixed effects", factor);
    size_t nrows = tv ? tv->nlevels : 1;
    size_t p = d->p, nv = d->nvars ? d->nvars : 1;
    size_t cells = 1;
    for (size_t v = 0; v < d->nvars; v++) {
        if (!d->vars[v].categorical || !d->vars[v].in_fixed) continue;
        if (cells > STATS_DESIGN_MAX_GRID_CELLS / d->vars[v].nlevels)
            return seterr(err, STATS_DESIGN_E_TOO_LARGE, "reference grid above %d cells",
                          STATS_DESIGN_MAX_GRID_CELLS);
        cells *= d->vars[v].nlevels;
    }
    double *xv = calloc(nv, sizeof *xv), *row = malloc((p ? p : 1) * sizeof *row);
    size_t *cv = calloc(nv, sizeof *cv);
    double *scratch = malloc((d->maxcols ? d->maxcols : 1) * sizeof *scratch);
    if (!xv || !row || !cv || !scratch) {
        free(xv); free(row); free(cv); free(scratch);
        return seterr(err, STATS_DESIGN_E_NOMEM, "out of memory");
    }
    for (size_t v = 0; v < d->nvars; v++) xv[v] = d->vars[v].grid;
    int rc = 0;
    for (size_t a = 0; !rc && a < nat; a++) {
        int found = 0;
        for (size_t v = 0; v < d->nvars; v++) {
            const dvar *dv = &d->vars[v];
            if (dv->plain && strcmp(d->var_labels[v], at[a].name) == 0) {
                if (!isfinite(at[a].value))
                    rc = seterr(err, STATS_DESIGN_E_AT, "%s=%g is not a finite value", at[a].name, at[a].value);
                xv[v] = at[a].value;
                found = 1;
            }
            for (size_t k = 0; !rc && k < dv->nreads; k++)
                if (strcmp(dv->reads[k], at[a].name) == 0)
                    rc = seterr(err, STATS_DESIGN_E_AT, "%s is used in %s: a grid value needs it as a plain term",
                                at[a].name, d->var_labels[v]);
        }
        if (!rc && !found)
            rc = seterr(err, STATS_DESIGN_E_AT, "%s is not a numeric variable of the fixed effects", at[a].name);
    }
    if (rc) {
        free(xv); free(row); free(cv); free(scratch);
        return rc;
    }
    memset(L, 0, nrows * p * sizeof *L);
    double wgt = (double)nrows / (double)cells;
    for (size_t c = 0; c < cells; c++) {
        size_t rem = c;
        for (size_t v = 0; v < d->nvars; v++) {
            if (!d->vars[v].categorical || !d->vars[v].in_fixed) continue;
            cv[v] = rem % d->vars[v].nlevels;
            rem /= d->vars[v].nlevels;
        }
        lin_row(d, &d->fixed, xv, cv, row, scratch);
        double *out = L + (tv ? cv[target] : 0) * p;
        for (size_t j = 0; j < p; j++) out[j] += wgt * row[j];
    }
    free(xv);
    free(row);
    free(cv);
    free(scratch);
    return 0;
}
