/* lmm.c - profiled-deviance REML/ML fitting of linear mixed models (MODEL.md section 9;
 * Bates et al. 2015, JSS 67(1): the penalized least-squares formulation of section 3 and
 * the profiled criteria of its equations (34) and (41)).  lmm.h describes the blockwise
 * factorization and the optimizer; the comments here say why each step is as it is.
 *
 * Notation: M = [X, y - c] (c = mean of y when X has an intercept: shifting y by a constant
 * only moves the intercept and keeps the Schur complements from cancelling leading digits),
 * block 1 = the terms on the grouping factor with most levels (K columns per level),
 * dense = all other random-effects columns (q2 of them).  For one theta:
 *   L_g L_g'   = Lam1' (Z1'Z1)_g Lam1 + I                      per level g of block 1
 *   C1M_g      = L_g^-1 Lam1' (Z1'M)_g,   C12_g = L_g^-1 Lam1' (Z1'Z2)_g Lam2
 *   L22 L22'   = Lam2' Z2'Z2 Lam2 + I - sum_g C12_g' C12_g
 *   C2M        = L22^-1 (Lam2' Z2'M - sum_g C12_g' C1M_g)
 *   Lm Lm'     = M'M - sum_g C1M_g' C1M_g - C2M' C2M           ((p+1) x (p+1))
 * so RX = Lm[0:p,0:p]', beta = RX^-1 Lm[p,0:p]', pwrss = Lm[p,p]^2.
 * C12_g is stored only on the dense columns that rows of level g touch, and L22 in an
 * envelope (row i from column efirst[i]): the envelope is the union of those column sets,
 * which contains all fill, so a nested factor (each level of block 1 inside one level of
 * the other factor) keeps L22 block diagonal however many levels it has, while a crossed
 * design gets the dense matrix it needs.
 */
#include "stats/lmm.h"
#include "stats/eigen.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Columns of [X, y] up to which M'M is summed four rows at a time (mtm_rows). */
#define STATS_LMM_MTM_BATCH_COLS 64

static const char *const lmm_messages[STATS_LMM_STATUS_COUNT] = {
    [STATS_LMM_OK] = "success",
    [STATS_LMM_E_NOMEM] = "out of memory",
    [STATS_LMM_E_ARG] = "invalid argument",
    [STATS_LMM_E_PARSE] = "formula does not parse",
    [STATS_LMM_E_UNSUPPORTED] = "formula construct not supported",
    [STATS_LMM_E_EMPTY] = "no data rows",
    [STATS_LMM_E_NO_COLUMN] = "formula names a column that is not in the data",
    [STATS_LMM_E_OUTCOME_TEXT] = "outcome is not numeric",
    [STATS_LMM_E_CONSTANT_OUTCOME] = "outcome is constant",
    [STATS_LMM_E_RANK] = "fixed-effects design is rank deficient",
    [STATS_LMM_E_ONE_LEVEL] = "factor with a single level",
    [STATS_LMM_E_DATA] = "invalid data for this model",
    [STATS_LMM_E_NO_RANEF] = "formula has no random-effects term",
    [STATS_LMM_E_NUMERIC] = "numerically singular system",
    [STATS_LMM_E_NO_CONVERGENCE] = "optimizer did not converge",
};

const char *stats_lmm_strerror(int status)
{
    if (status < 0 || status >= STATS_LMM_STATUS_COUNT || !lmm_messages[status])
        return "unknown lmm status";
    return lmm_messages[status];
}

void stats_lmm_options_default(stats_lmm_options *o)
{
    o->reml = 1;
    o->xtol = 1e-10;
    o->gtol = 1e-9;
    o->max_iter = 500;
    o->max_eval = 100000;
    o->fd_step = 1e-4;
    o->singular_tol = 1e-4;
}

typedef struct reterm {
    size_t k, nl;
    size_t th_off, nth;
    size_t t_off;     /* offset of its k x k factor in fit->T */
    int block1;
    size_t col1;      /* first column within the K block (block 1) */
    size_t doff;      /* first dense column (others) */
    const size_t *idx;
    const double *Z;
} reterm;

struct stats_lmm_fit {
    const stats_design *d;
    stats_design *own_d;
    stats_formula *own_f;
    stats_lmm_options opt;
    size_t n, p, m, nre, ntheta, K, l1, q2, q;
    reterm *re;
    double yshift;
    /* cross-products, formed once */
    double *ZtZ1, *ZtM1, *Z1tZ2, *Z2tZ2, *Z2tM, *MtM; /* Z1tZ2 compact, Z2tZ2 envelope */
    /* dense part: one k-block per level of each other term, and the envelope of L22 */
    size_t nblk2, *blk_start, *blk_term, *col_blk, *efirst, *eoff, *lastrow, envlen;
    size_t *c1off, *c1col; /* dense columns touched by the rows of each block-1 level */
    /* workspace of one evaluation (written through const fits: see lmm.h) */
    double *T, *Lam1, *L1, *C1M, *C12, *L22, *C2M, *Lm, *wk, *wk2, *u;
    size_t wklen;
    /* results */
    double *theta, *lower, *beta, *vcov, *Sigma, *b, *condsd;
    double *w;        /* prior weights (n), NULL for none */
    double ldW;       /* sum of log w: the criterion's weight term (0 without weights) */
    char **theta_names;
    double sigma, crit, ldL2, ldRX2, pwrss;
    int singular;
    stats_lmm_convergence conv;
    size_t nvc;
    stats_lmm_varcorr_row *vc;
    size_t ngf;
    const char **gf_name;
    size_t *gf_nl;
    size_t evals;
};

static int seterr(stats_lmm_error *err, int status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}

/* ---- small dense linear algebra (row-major, leading dimension = n) ------------------- */

/* In-place lower Cholesky of the n x n matrix A (lower triangle read); upper set to 0.
 * Returns the index + 1 of the first non-positive pivot, 0 on success. */
static size_t chol_lower(double *A, size_t n)
{
    for (size_t j = 0; j < n; j++) {
        double *aj = A + j * n;
        double s = aj[j];
        for (size_t k = 0; k < j; k++) s -= aj[k] * aj[k];
        if (!(s > 0)) return j + 1;
        double l = sqrt(s);
        aj[j] = l;
        for (size_t i = j + 1; i < n; i++) {
            double *ai = A + i * n;
            double t = ai[j];
            for (size_t k = 0; k < j; k++) t -= ai[k] * aj[k];
            ai[j] = t / l;
        }
        for (size_t k = j + 1; k < n; k++) aj[k] = 0;
    }
    return 0;
}

/* Solves L X = B in place; L n x n lower, B n x nc (leading dimension ldb). */
static void fwd_solve(const double *L, size_t n, double *B, size_t nc, size_t ldb)
{
    for (size_t i = 0; i < n; i++) {
        double *bi = B + i * ldb;
        for (size_t k = 0; k < i; k++) {
            double l = L[i * n + k];
            if (l == 0) continue;
            const double *bk = B + k * ldb;
            for (size_t c = 0; c < nc; c++) bi[c] -= l * bk[c];
        }
        double d = L[i * n + i];
        for (size_t c = 0; c < nc; c++) bi[c] /= d;
    }
}

/* Solves L' x = b in place for one vector. */
static void back_solve_t(const double *L, size_t n, double *x)
{
    for (size_t i = n; i-- > 0;) {
        double s = x[i];
        for (size_t k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
        x[i] = s / L[i * n + i];
    }
}

/* ---- construction ------------------------------------------------------------------- */

static void fit_release(stats_lmm_fit *f)
{
    free(f->re);
    free(f->blk_start); free(f->blk_term); free(f->col_blk); free(f->efirst); free(f->eoff);
    free(f->lastrow); free(f->c1off); free(f->c1col);
    free(f->ZtZ1); free(f->ZtM1); free(f->Z1tZ2); free(f->Z2tZ2); free(f->Z2tM); free(f->MtM);
    free(f->T); free(f->Lam1); free(f->L1); free(f->C1M); free(f->C12); free(f->L22);
    free(f->C2M); free(f->Lm); free(f->wk); free(f->wk2); free(f->u);
    free(f->theta); free(f->lower); free(f->beta); free(f->vcov); free(f->Sigma); free(f->w);
    free(f->b); free(f->condsd);
    if (f->theta_names)
        for (size_t i = 0; i < f->ntheta; i++) free(f->theta_names[i]);
    free(f->theta_names);
    free(f->vc);
    free(f->gf_name);
    free(f->gf_nl);
}

void stats_lmm_free(stats_lmm_fit *fit)
{
    if (!fit) return;
    fit_release(fit);
    stats_design_free(fit->own_d);
    stats_formula_free(fit->own_f);
    free(fit);
}

static char *name_join(const char *a, const char *b, const char *c)
{
    size_t n = strlen(a) + strlen(b) + (c ? strlen(c) + 1 : 0) + 2;
    char *s = malloc(n);
    if (!s) return NULL;
    if (c) snprintf(s, n, "%s.%s.%s", a, b, c);
    else snprintf(s, n, "%s.%s", a, b);
    return s;
}

typedef struct gbpair { size_t g, b; } gbpair;

static int cmp_gbpair(const void *x, const void *y)
{
    const gbpair *a = x, *b = y;
    if (a->g != b->g) return a->g < b->g ? -1 : 1;
    return a->b < b->b ? -1 : a->b > b->b;
}

/* Dense blocks, the columns each block-1 level touches, and the envelope of L22. */
static int dense_layout(stats_lmm_fit *f, stats_lmm_error *err)
{
    size_t n = f->n, l1 = f->l1, q2 = f->q2, nb = 0, nd = 0;
    for (size_t r = 0; r < f->nre; r++)
        if (!f->re[r].block1) {
            nb += f->re[r].nl;
            nd++;
        }
    f->nblk2 = nb;
    f->blk_start = calloc(nb + 1, sizeof *f->blk_start);
    f->blk_term = calloc(nb + 1, sizeof *f->blk_term);
    f->col_blk = calloc(q2 + 1, sizeof *f->col_blk);
    f->efirst = calloc(q2 + 1, sizeof *f->efirst);
    f->eoff = calloc(q2 + 1, sizeof *f->eoff);
    f->lastrow = calloc(q2 + 1, sizeof *f->lastrow);
    f->c1off = calloc(l1 + 1, sizeof *f->c1off);
    size_t *base = calloc(f->nre, sizeof *base);
    gbpair *pr = malloc((n * nd > 0 ? n * nd : 1) * sizeof *pr);
    if (!f->blk_start || !f->blk_term || !f->col_blk || !f->efirst || !f->eoff || !f->lastrow ||
        !f->c1off || !base || !pr) {
        free(base);
        free(pr);
        return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
    }
    size_t b = 0;
    for (size_t r = 0; r < f->nre; r++) {
        const reterm *t = &f->re[r];
        if (t->block1) continue;
        base[r] = b;
        for (size_t l = 0; l < t->nl; l++, b++) {
            f->blk_start[b] = t->doff + l * t->k;
            f->blk_term[b] = r;
            for (size_t j = 0; j < t->k; j++) f->col_blk[t->doff + l * t->k + j] = b;
        }
    }
    f->blk_start[nb] = q2;
    size_t np = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t r = 0; r < f->nre; r++)
            if (!f->re[r].block1) pr[np++] = (gbpair){f->re[0].idx[i], base[r] + f->re[r].idx[i]};
    qsort(pr, np, sizeof *pr, cmp_gbpair);
    size_t nu = 0;
    for (size_t i = 0; i < np; i++)
        if (i == 0 || pr[i].g != pr[i - 1].g || pr[i].b != pr[i - 1].b) pr[nu++] = pr[i];
    size_t ncol = 0;
    for (size_t i = 0; i < nu; i++) {
        size_t k = f->re[f->blk_term[pr[i].b]].k;
        f->c1off[pr[i].g + 1] += k;
        ncol += k;
    }
    for (size_t g = 0; g < l1; g++) f->c1off[g + 1] += f->c1off[g];
    f->c1col = malloc((ncol ? ncol : 1) * sizeof *f->c1col);
    if (!f->c1col) {
        free(base);
        free(pr);
        return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
    }
    {
        size_t w = 0;
        for (size_t i = 0; i < nu; i++) {
            size_t k = f->re[f->blk_term[pr[i].b]].k;
            for (size_t j = 0; j < k; j++) f->c1col[w++] = f->blk_start[pr[i].b] + j;
        }
    }
    free(base);
    free(pr);
    /* Envelope: a row starts at the first column it shares a block-1 level with; these are
     * block starts, so whole k x k blocks are inside it. */
    for (size_t c = 0; c < q2; c++) f->efirst[c] = f->blk_start[f->col_blk[c]];
    for (size_t g = 0; g < l1; g++) {
        size_t lo = f->c1off[g], hi = f->c1off[g + 1];
        if (lo == hi) continue;
        size_t minc = f->c1col[lo];
        for (size_t a = lo; a < hi; a++)
            if (f->efirst[f->c1col[a]] > minc) f->efirst[f->c1col[a]] = minc;
    }
    f->envlen = 0;
    for (size_t c = 0; c < q2; c++) {
        f->eoff[c] = f->envlen;
        f->envlen += c - f->efirst[c] + 1;
    }
    f->eoff[q2] = f->envlen;
    /* lastrow[j]: the last row whose envelope reaches column j (bounds sparse solves). */
    for (size_t c = 0; c < q2; c++) f->lastrow[c] = c;
    for (size_t c = 0; c < q2; c++)
        if (f->lastrow[f->efirst[c]] < c) f->lastrow[f->efirst[c]] = c;
    for (size_t c = 1; c < q2; c++)
        if (f->lastrow[c] < f->lastrow[c - 1]) f->lastrow[c] = f->lastrow[c - 1];
    return 0;
}

/* Lays out terms, allocates everything, forms the cross-products. */
/* M'M += the rows of M = [X, y - shift] (times sqrt(w) with prior weights), four rows per
 * pass over the triangle: every element still takes its terms row after row, in row order,
 * as the row loop of fit_setup would add them. */
static void mtm_rows(const double *X, const double *y, const double *w, size_t n, size_t p, double shift,
                     double *MtM)
{
    size_t m = p + 1, i = 0;
    double R[4][STATS_LMM_MTM_BATCH_COLS];
    if (m > STATS_LMM_MTM_BATCH_COLS) {
        i = n; /* too wide for the batch rows: all of them below, one by one */
        for (size_t r = 0; r < n; r++) {
            double sw = w ? sqrt(w[r]) : 1.0;
            for (size_t a = 0; a < m; a++) {
                double va = a < p ? X[r * p + a] : y[r] - shift;
                if (w) va *= sw;
                for (size_t c = 0; c <= a; c++) {
                    double vc = c < p ? X[r * p + c] : y[r] - shift;
                    if (w) vc *= sw;
                    MtM[a * m + c] += va * vc;
                }
            }
        }
    }
    for (; i < n; i += 4) {
        size_t nb = n - i < 4 ? n - i : 4;
        for (size_t b = 0; b < nb; b++) {
            double sw = w ? sqrt(w[i + b]) : 1.0;
            memcpy(R[b], X + (i + b) * p, p * sizeof **R);
            R[b][p] = y[i + b] - shift;
            if (w)
                for (size_t a = 0; a < m; a++) R[b][a] *= sw;
        }
        if (nb == 4) {
            for (size_t a = 0; a < m; a++) {
                double a0 = R[0][a], a1 = R[1][a], a2 = R[2][a], a3 = R[3][a];
                double *Ma = MtM + a * m;
                for (size_t c = 0; c <= a; c++)
                    Ma[c] = (((Ma[c] + a0 * R[0][c]) + a1 * R[1][c]) + a2 * R[2][c]) + a3 * R[3][c];
            }
        } else {
            for (size_t b = 0; b < nb; b++)
                for (size_t a = 0; a < m; a++)
                    for (size_t c = 0; c <= a; c++) MtM[a * m + c] += R[b][a] * R[b][c];
        }
    }
}

static int fit_setup(stats_lmm_fit *f, stats_lmm_error *err)
{
    const stats_design *d = f->d;
    size_t n = f->n = stats_design_n(d), p = f->p = stats_design_p(d), m = f->m = p + 1;
    size_t nre = f->nre = stats_design_nre(d);
    if (nre == 0) return seterr(err, STATS_LMM_E_NO_RANEF, "no random-effects term: write (1 | group)");
    if (n <= p) return seterr(err, STATS_LMM_E_DATA, "%zu rows for %zu fixed effects", n, p);
    f->re = calloc(nre, sizeof *f->re);
    if (!f->re) return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
    const char *g1 = stats_design_re_group(d, 0);
    size_t th = 0, toff = 0, K = 0, q2 = 0;
    for (size_t r = 0; r < nre; r++) {
        reterm *t = &f->re[r];
        t->k = stats_design_re_k(d, r);
        if (t->k > STATS_LMM_MAX_TERM_COLUMNS)
            return seterr(err, STATS_LMM_E_UNSUPPORTED, "random-effects term on '%s' has %zu columns "
                          "(at most %d)", stats_design_re_group(d, r), t->k, STATS_LMM_MAX_TERM_COLUMNS);
        t->nl = stats_design_re_nlevels(d, r);
        t->idx = stats_design_re_index(d, r);
        t->Z = stats_design_re_Z(d, r);
        t->th_off = th;
        t->nth = t->k * (t->k + 1) / 2;
        th += t->nth;
        t->t_off = toff;
        toff += t->k * t->k;
        t->block1 = strcmp(stats_design_re_group(d, r), g1) == 0;
        if (t->block1) {
            t->col1 = K;
            K += t->k;
        } else {
            t->doff = q2;
            q2 += t->k * t->nl;
        }
    }
    size_t l1 = f->re[0].nl;
    f->ntheta = th;
    f->K = K;
    f->l1 = l1;
    f->q2 = q2;
    f->q = l1 * K + q2;
    size_t big = K > m ? K : m;
    f->wklen = big * big + big * m + 2 * STATS_LMM_MAX_TERM_COLUMNS + 64;
#define ALLOC(ptr, cnt) do { if (!((ptr) = calloc((cnt) > 0 ? (cnt) : 1, sizeof *(ptr)))) \
        return seterr(err, STATS_LMM_E_NOMEM, "out of memory"); } while (0)
    ALLOC(f->ZtZ1, l1 * K * K);
    ALLOC(f->ZtM1, l1 * K * m);
    {
        int rc = dense_layout(f, err);
        if (rc) return rc;
    }
    ALLOC(f->Z1tZ2, K * f->c1off[l1]);
    ALLOC(f->Z2tZ2, f->envlen);
    ALLOC(f->Z2tM, q2 * m);
    ALLOC(f->MtM, m * m);
    ALLOC(f->T, toff);
    ALLOC(f->Lam1, K * K);
    ALLOC(f->L1, l1 * K * K);
    ALLOC(f->C1M, l1 * K * m);
    ALLOC(f->C12, K * f->c1off[l1]);
    ALLOC(f->L22, f->envlen);
    ALLOC(f->C2M, q2 * m);
    ALLOC(f->Lm, m * m);
    ALLOC(f->wk, f->wklen);
    ALLOC(f->wk2, f->wklen);
    ALLOC(f->u, f->q);
    ALLOC(f->theta, th);
    ALLOC(f->lower, th);
    ALLOC(f->beta, p);
    ALLOC(f->vcov, p * p);
    ALLOC(f->Sigma, toff);
    ALLOC(f->b, f->q);
    ALLOC(f->condsd, f->q);
    ALLOC(f->theta_names, th);
    ALLOC(f->gf_name, nre);
    ALLOC(f->gf_nl, nre);
    size_t nvc = 1;
    for (size_t r = 0; r < nre; r++) nvc += f->re[r].nth;
    f->nvc = nvc;
    ALLOC(f->vc, nvc);
#undef ALLOC
    /* theta: lower triangle by column; names as lme4's (factor, row, column). */
    for (size_t r = 0; r < nre; r++) {
        const reterm *t = &f->re[r];
        size_t i = t->th_off;
        const char *grp = stats_design_re_group(d, r);
        for (size_t c = 0; c < t->k; c++) {
            for (size_t row = c; row < t->k; row++, i++) {
                f->lower[i] = row == c ? 0.0 : -HUGE_VAL;
                f->theta[i] = row == c ? 1.0 : 0.0;
                f->theta_names[i] = row == c
                    ? name_join(grp, stats_design_re_colname(d, r, c), NULL)
                    : name_join(grp, stats_design_re_colname(d, r, row), stats_design_re_colname(d, r, c));
                if (!f->theta_names[i]) return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
            }
        }
    }
    for (size_t r = 0; r < nre; r++) {
        const char *g = stats_design_re_group(d, r);
        size_t k = 0;
        while (k < f->ngf && strcmp(f->gf_name[k], g) != 0) k++;
        if (k == f->ngf) {
            f->gf_name[k] = g;
            f->gf_nl[k] = f->re[r].nl;
            f->ngf++;
        }
    }
    /* Cross-products in one pass over the rows. */
    const double *X = stats_design_X(d), *y = stats_design_y(d);
    double shift = 0;
    if (stats_design_has_intercept(d)) {
        for (size_t i = 0; i < n; i++) shift += y[i];
        shift /= (double)n;
    }
    f->yshift = shift;
    mtm_rows(X, y, f->w, n, p, shift, f->MtM);
    double *Mrow = f->wk, *z1 = f->wk + m;
    size_t dk = 0;
    for (size_t r = 0; r < nre; r++) if (!f->re[r].block1) dk += f->re[r].k;
    size_t *nzc = malloc((dk ? dk : 1) * sizeof *nzc);
    double *nzv = malloc((dk ? dk : 1) * sizeof *nzv);
    if (!nzc || !nzv) {
        free(nzc);
        free(nzv);
        return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        /* prior weights: every row of [X y] and Z times sqrt(w), as lme4's weighted PLS */
        double sw = f->w ? sqrt(f->w[i]) : 1.0;
        memcpy(Mrow, X + i * p, p * sizeof *Mrow);
        Mrow[p] = y[i] - shift;
        if (f->w)
            for (size_t a = 0; a < m; a++) Mrow[a] *= sw;
        size_t g = f->re[0].idx[i];
        size_t nnz = 0;
        for (size_t r = 0; r < nre; r++) {
            const reterm *t = &f->re[r];
            const double *zr = t->Z + i * t->k;
            if (t->block1) {
                for (size_t j = 0; j < t->k; j++) z1[t->col1 + j] = sw * zr[j];
            } else {
                for (size_t j = 0; j < t->k; j++) {
                    nzc[nnz] = t->doff + t->idx[i] * t->k + j;
                    nzv[nnz++] = sw * zr[j];
                }
            }
        }
        double *G = f->ZtZ1 + g * K * K, *GM = f->ZtM1 + g * K * m;
        for (size_t a = 0; a < K; a++) {
            for (size_t c = 0; c < K; c++) G[a * K + c] += z1[a] * z1[c];
            for (size_t c = 0; c < m; c++) GM[a * m + c] += z1[a] * Mrow[c];
        }
        if (q2) {
            size_t base = f->c1off[g], cg = f->c1off[g + 1] - base;
            const size_t *cols = f->c1col + base;
            double *G12 = f->Z1tZ2 + K * base;
            for (size_t s = 0; s < nnz; s++) {
                size_t c = nzc[s];
                double v = nzv[s];
                size_t lo = 0, hi = cg; /* position of c in the level's sorted list */
                while (lo + 1 < hi) {
                    size_t mid = (lo + hi) / 2;
                    if (cols[mid] <= c) lo = mid;
                    else hi = mid;
                }
                for (size_t a = 0; a < K; a++) G12[a * cg + lo] += z1[a] * v;
                double *row = f->Z2tZ2 + f->eoff[c] - f->efirst[c];
                for (size_t s2 = 0; s2 < nnz; s2++)
                    if (nzc[s2] <= c) row[nzc[s2]] += v * nzv[s2];
                for (size_t a = 0; a < m; a++) f->Z2tM[c * m + a] += v * Mrow[a];
            }
        }
    }
    free(nzc);
    free(nzv);
    for (size_t a = 0; a < m; a++)
        for (size_t c = a + 1; c < m; c++) f->MtM[a * m + c] = f->MtM[c * m + a];
    return 0;
}

/* ---- one evaluation ----------------------------------------------------------------- */

static void build_lambda(const stats_lmm_fit *f, const double *theta)
{
    size_t K = f->K;
    memset(f->Lam1, 0, K * K * sizeof *f->Lam1);
    for (size_t r = 0; r < f->nre; r++) {
        const reterm *t = &f->re[r];
        double *T = f->T + t->t_off;
        size_t k = t->k, i = t->th_off;
        memset(T, 0, k * k * sizeof *T);
        for (size_t c = 0; c < k; c++)
            for (size_t row = c; row < k; row++) T[row * k + c] = theta[i++];
        if (t->block1)
            for (size_t a = 0; a < k; a++)
                for (size_t c = 0; c < k; c++) f->Lam1[(t->col1 + a) * K + t->col1 + c] = T[a * k + c];
    }
}

/* ---- envelope storage of the dense part: row i holds columns efirst[i]..i ---- */

static double *env_row(const stats_lmm_fit *f, double *E, size_t i)
{
    return E + f->eoff[i] - f->efirst[i];
}

/* In-place Cholesky of the envelope matrix; 0 or index + 1 of a non-positive pivot.  No
 * fill leaves the envelope (George and Liu), so the storage is final. */
static size_t env_chol(const stats_lmm_fit *f, double *E)
{
    for (size_t i = 0; i < f->q2; i++) {
        size_t fi = f->efirst[i];
        double *Li = env_row(f, E, i);
        for (size_t j = fi; j < i; j++) {
            size_t fj = f->efirst[j];
            const double *Lj = env_row(f, E, j);
            double t = Li[j];
            for (size_t k = fi > fj ? fi : fj; k < j; k++) t -= Li[k] * Lj[k];
            Li[j] = t / Lj[j];
        }
        double dd = Li[i];
        for (size_t k = fi; k < i; k++) dd -= Li[k] * Li[k];
        if (!(dd > 0)) return i + 1;
        Li[i] = sqrt(dd);
    }
    return 0;
}

/* Solves L X = B in place, B q2 x nc (leading dimension nc). */
static void env_fwd(const stats_lmm_fit *f, const double *E, double *B, size_t nc)
{
    for (size_t i = 0; i < f->q2; i++) {
        const double *Li = E + f->eoff[i] - f->efirst[i];
        double *bi = B + i * nc;
        for (size_t j = f->efirst[i]; j < i; j++) {
            double l = Li[j];
            if (l == 0) continue;
            const double *bj = B + j * nc;
            for (size_t c = 0; c < nc; c++) bi[c] -= l * bj[c];
        }
        for (size_t c = 0; c < nc; c++) bi[c] /= Li[i];
    }
}

/* Solves L' x = b in place. */
static void env_back_t(const stats_lmm_fit *f, const double *E, double *x)
{
    for (size_t i = f->q2; i-- > 0;) {
        const double *Li = E + f->eoff[i] - f->efirst[i];
        x[i] /= Li[i];
        double xi = x[i];
        for (size_t j = f->efirst[i]; j < i; j++) x[j] -= Li[j] * xi;
    }
}

/* Forward solve L X = B for a right-hand side that is zero above row r0 (X q2 x nc, zero
 * on entry outside rows r0..): only the rows the envelope reaches are visited.  Returns
 * the last row written, for the caller to clear. */
static size_t env_fwd_sparse(const stats_lmm_fit *f, const double *E, double *X, size_t nc, size_t r0)
{
    size_t reach = f->lastrow[r0], last = r0;
    for (size_t i = r0; i < f->q2 && i <= reach; i++) {
        size_t fi = f->efirst[i] > r0 ? f->efirst[i] : r0;
        const double *Li = E + f->eoff[i] - f->efirst[i];
        double *xi = X + i * nc;
        for (size_t j = fi; j < i; j++) {
            double l = Li[j];
            if (l == 0) continue;
            const double *xj = X + j * nc;
            for (size_t c = 0; c < nc; c++) xi[c] -= l * xj[c];
        }
        int nz = 0;
        for (size_t c = 0; c < nc; c++) {
            xi[c] /= Li[i];
            if (xi[c] != 0) nz = 1;
        }
        if (nz) {
            last = i;
            if (f->lastrow[i] > reach) reach = f->lastrow[i];
        }
    }
    return last;
}

/* B := Lam2' B for a matrix with q2 rows (q2 x nc, leading dimension nc). */
static void lam2_left(const stats_lmm_fit *f, double *B, size_t nc)
{
    for (size_t r = 0; r < f->nre; r++) {
        const reterm *t = &f->re[r];
        if (t->block1) continue;
        const double *T = f->T + t->t_off;
        size_t k = t->k;
        for (size_t l = 0; l < t->nl; l++) {
            size_t c0 = t->doff + l * k;
            for (size_t c = 0; c < nc; c++) {
                double tmp[STATS_LMM_MAX_TERM_COLUMNS];
                for (size_t j = 0; j < k; j++) {
                    double s = 0;
                    for (size_t a = j; a < k; a++) s += T[a * k + j] * B[(c0 + a) * nc + c];
                    tmp[j] = s;
                }
                for (size_t j = 0; j < k; j++) B[(c0 + j) * nc + c] = tmp[j];
            }
        }
    }
}

/* Factors the system at theta (results in the workspace).  Returns 0 or STATS_LMM_E_NUMERIC. */
static int factor_at(const stats_lmm_fit *f, const double *theta, double *ldL2, double *ldRX2,
                     double *pwrss)
{
    size_t K = f->K, m = f->m, p = f->p, q2 = f->q2, l1 = f->l1;
    build_lambda(f, theta);
    double ld = 0, dprod = 1.0;
    double *S = f->Lm;
    memcpy(S, f->MtM, m * m * sizeof *S);
    double *A22 = f->L22, *B2M = f->C2M;
    if (q2) {
        /* A22 = Lam2' Z2'Z2 Lam2 + I on the envelope, block by block. */
        for (size_t i = 0; i < q2; i++) {
            size_t bi = f->col_blk[i], i0 = f->blk_start[bi], ii = i - i0;
            const reterm *ti = &f->re[f->blk_term[bi]];
            const double *Ti = f->T + ti->t_off;
            double *Ai = env_row(f, A22, i);
            for (size_t j = f->efirst[i]; j <= i; j++) {
                size_t bj = f->col_blk[j], j0 = f->blk_start[bj], jj = j - j0;
                const reterm *tj = &f->re[f->blk_term[bj]];
                const double *Tj = f->T + tj->t_off;
                double sum = 0;
                for (size_t a = ii; a < ti->k; a++)
                    for (size_t c = jj; c < tj->k; c++) {
                        size_t x = i0 + a, y = j0 + c;
                        double z = x >= y ? env_row(f, f->Z2tZ2, x)[y] : env_row(f, f->Z2tZ2, y)[x];
                        sum += Ti[a * ti->k + ii] * z * Tj[c * tj->k + jj];
                    }
                Ai[j] = sum + (i == j ? 1.0 : 0.0);
            }
        }
        memcpy(B2M, f->Z2tM, q2 * m * sizeof *B2M);
        lam2_left(f, B2M, m);
    }
    const double *Lam = f->Lam1;
    double *W = f->wk;
    if (K == 1 && !q2) {
        /* One scalar random effect per level (a random intercept alone): the loop below
         * with its K x K products written out, the same operations in the same order (at
         * 600,000 rows a rounding apart already moves the optimizer's path). */
        const double lam = Lam[0];
        for (size_t g = 0; g < l1; g++) {
            double v = lam * (f->ZtZ1[g] * lam) + 1.0;
            if (!(v > 0)) return STATS_LMM_E_NUMERIC;
            double l = sqrt(v);
            f->L1[g] = l;
            dprod *= l;
            if (dprod > 1e280) {
                ld += 2.0 * log(dprod);
                dprod = 1.0;
            }
            const double *GM = f->ZtM1 + g * m;
            double *C = f->C1M + g * m;
            for (size_t c = 0; c < m; c++) C[c] = lam * GM[c] / l;
        }
        /* S -= sum_g C_g C_g', four levels per pass over S; every element still takes its
         * subtractions one level after the other, in level order. */
        size_t g = 0;
        for (; g + 4 <= l1; g += 4) {
            const double *C0 = f->C1M + g * m, *C1 = C0 + m, *C2 = C1 + m, *C3 = C2 + m;
            for (size_t a = 0; a < m; a++) {
                double a0 = C0[a], a1 = C1[a], a2 = C2[a], a3 = C3[a];
                double *Sa = S + a * m;
                for (size_t c = 0; c <= a; c++)
                    Sa[c] = (((Sa[c] - a0 * C0[c]) - a1 * C1[c]) - a2 * C2[c]) - a3 * C3[c];
            }
        }
        for (; g < l1; g++) {
            const double *C = f->C1M + g * m;
            for (size_t a = 0; a < m; a++) {
                double ca = C[a];
                double *Sa = S + a * m;
                for (size_t c = 0; c <= a; c++) Sa[c] -= ca * C[c];
            }
        }
    }
    for (size_t g = 0; g < l1 && !(K == 1 && !q2); g++) {
        const double *G = f->ZtZ1 + g * K * K;
        double *Lg = f->L1 + g * K * K;
        /* Lg := Lam' G Lam + I, via W = G Lam. */
        for (size_t a = 0; a < K; a++)
            for (size_t c = 0; c < K; c++) {
                double s = 0;
                for (size_t e = c; e < K; e++) s += G[a * K + e] * Lam[e * K + c];
                W[a * K + c] = s;
            }
        for (size_t a = 0; a < K; a++)
            for (size_t c = 0; c <= a; c++) {
                double s = 0;
                for (size_t e = a; e < K; e++) s += Lam[e * K + a] * W[e * K + c];
                Lg[a * K + c] = s + (a == c ? 1.0 : 0.0);
            }
        if (chol_lower(Lg, K)) return STATS_LMM_E_NUMERIC;
        /* Pivots of a matrix >= I are >= 1: multiply them up and take one log per 1e280
         * (the log was a tenth of an evaluation). */
        for (size_t a = 0; a < K; a++) {
            dprod *= Lg[a * K + a];
            if (dprod > 1e280) {
                ld += 2.0 * log(dprod);
                dprod = 1.0;
            }
        }
        /* C1M_g = Lg^-1 Lam' ZtM_g */
        const double *GM = f->ZtM1 + g * K * m;
        double *C = f->C1M + g * K * m;
        for (size_t a = 0; a < K; a++)
            for (size_t c = 0; c < m; c++) {
                double s = 0;
                for (size_t e = a; e < K; e++) s += Lam[e * K + a] * GM[e * m + c];
                C[a * m + c] = s;
            }
        fwd_solve(Lg, K, C, m, m);
        for (size_t a = 0; a < m; a++)
            for (size_t c = 0; c <= a; c++) {
                double s = 0;
                for (size_t e = 0; e < K; e++) s += C[e * m + a] * C[e * m + c];
                S[a * m + c] -= s;
            }
        if (q2) {
            size_t base = f->c1off[g], cg = f->c1off[g + 1] - base;
            const size_t *cols = f->c1col + base;
            const double *G12 = f->Z1tZ2 + K * base;
            double *C12 = f->C12 + K * base;
            for (size_t a = 0; a < K; a++)
                for (size_t c = 0; c < cg; c++) {
                    double s = 0;
                    for (size_t e = a; e < K; e++) s += Lam[e * K + a] * G12[e * cg + c];
                    C12[a * cg + c] = s;
                }
            /* times Lam2: the level's columns come in whole blocks */
            for (size_t q = 0; q < cg;) {
                size_t bq = f->col_blk[cols[q]];
                const reterm *t = &f->re[f->blk_term[bq]];
                const double *T = f->T + t->t_off;
                size_t k = t->k;
                for (size_t a = 0; a < K; a++) {
                    double *row = C12 + a * cg + q, tmp[STATS_LMM_MAX_TERM_COLUMNS];
                    for (size_t j = 0; j < k; j++) {
                        double s = 0;
                        for (size_t e = j; e < k; e++) s += row[e] * T[e * k + j];
                        tmp[j] = s;
                    }
                    memcpy(row, tmp, k * sizeof *row);
                }
                q += k;
            }
            fwd_solve(Lg, K, C12, cg, cg);
            for (size_t e = 0; e < K; e++) {
                const double *ce = C12 + e * cg;
                for (size_t a = 0; a < cg; a++) {
                    double v = ce[a];
                    if (v == 0) continue;
                    double *Ar = env_row(f, A22, cols[a]);
                    for (size_t c = 0; c <= a; c++) Ar[cols[c]] -= v * ce[c];
                    for (size_t c = 0; c < m; c++) B2M[cols[a] * m + c] -= v * C[e * m + c];
                }
            }
        }
    }
    if (q2) {
        if (env_chol(f, A22)) return STATS_LMM_E_NUMERIC;
        for (size_t a = 0; a < q2; a++) {
            dprod *= env_row(f, A22, a)[a];
            if (dprod > 1e280) {
                ld += 2.0 * log(dprod);
                dprod = 1.0;
            }
        }
        env_fwd(f, A22, B2M, m);
        for (size_t a = 0; a < m; a++)
            for (size_t c = 0; c <= a; c++) {
                double s = 0;
                for (size_t e = 0; e < q2; e++) s += B2M[e * m + a] * B2M[e * m + c];
                S[a * m + c] -= s;
            }
    }
    ld += 2.0 * log(dprod);
    /* The outcome pivot is the penalized residual: zero only for an exact fit. */
    size_t bad = chol_lower(S, m);
    if (bad && bad <= p) return STATS_LMM_E_NUMERIC;
    double ldrx = 0;
    for (size_t a = 0; a < p; a++) ldrx += 2.0 * log(S[a * m + a]);
    *ldL2 = ld;
    *ldRX2 = ldrx;
    *pwrss = bad ? 0.0 : S[p * m + p] * S[p * m + p];
    return 0;
}

static double profiled(const stats_lmm_fit *f, double ldL2, double ldRX2, double pwrss)
{
    double n = (double)f->n, p = (double)f->p;
    const double two_pi = 6.283185307179586476925286766559;
    if (f->opt.reml) {
        double nmp = n - p;
        return ldL2 + ldRX2 + nmp * (1.0 + log(two_pi * pwrss / nmp)) - f->ldW;
    }
    return ldL2 + n * (1.0 + log(two_pi * pwrss / n)) - f->ldW;
}

/* Coefficients at the factored theta: beta (shifted intercept, as in M) and u. */
static void solve_coef(const stats_lmm_fit *f, double *beta, double *u)
{
    size_t K = f->K, m = f->m, p = f->p, q2 = f->q2, l1 = f->l1;
    const double *S = f->Lm;
    for (size_t j = 0; j < p; j++) beta[j] = S[p * m + j];
    /* Lxx' beta = lyx */
    for (size_t i = p; i-- > 0;) {
        double s = beta[i];
        for (size_t k = i + 1; k < p; k++) s -= S[k * m + i] * beta[k];
        beta[i] = s / S[i * m + i];
    }
    double *u2 = u + l1 * K;
    for (size_t a = 0; a < q2; a++) {
        double s = f->C2M[a * m + p];
        for (size_t j = 0; j < p; j++) s -= f->C2M[a * m + j] * beta[j];
        u2[a] = s;
    }
    if (q2) env_back_t(f, f->L22, u2);
    for (size_t g = 0; g < l1; g++) {
        const double *C = f->C1M + g * K * m;
        double *ug = u + g * K;
        for (size_t a = 0; a < K; a++) {
            double s = C[a * m + p];
            for (size_t j = 0; j < p; j++) s -= C[a * m + j] * beta[j];
            if (q2) {
                size_t base = f->c1off[g], cg = f->c1off[g + 1] - base;
                const size_t *cols = f->c1col + base;
                const double *c12 = f->C12 + K * base + a * cg;
                for (size_t c = 0; c < cg; c++) s -= c12[c] * u2[cols[c]];
            }
            ug[a] = s;
        }
        back_solve_t(f->L1 + g * K * K, K, ug);
    }
}

/* b = Lambda u (same layout as u). */
static void lambda_times(const stats_lmm_fit *f, const double *u, double *b)
{
    size_t K = f->K;
    for (size_t g = 0; g < f->l1; g++)
        for (size_t a = 0; a < K; a++) {
            double s = 0;
            for (size_t c = 0; c <= a; c++) s += f->Lam1[a * K + c] * u[g * K + c];
            b[g * K + a] = s;
        }
    for (size_t r = 0; r < f->nre; r++) {
        const reterm *t = &f->re[r];
        if (t->block1) continue;
        const double *T = f->T + t->t_off;
        for (size_t l = 0; l < t->nl; l++) {
            size_t c0 = f->l1 * K + t->doff + l * t->k;
            for (size_t a = 0; a < t->k; a++) {
                double s = 0;
                for (size_t c = 0; c <= a; c++) s += T[a * t->k + c] * u[c0 + c];
                b[c0 + a] = s;
            }
        }
    }
}

/* Index into u / b of coefficient j of term r at level l. */
static size_t coef_index(const stats_lmm_fit *f, size_t r, size_t l, size_t j)
{
    const reterm *t = &f->re[r];
    if (t->block1) return l * f->K + t->col1 + j;
    return f->l1 * f->K + t->doff + l * t->k + j;
}

/* ---- public evaluation entry points -------------------------------------------------- */

int stats_lmm_devcomp_at(const stats_lmm_fit *fit, const double *theta, stats_lmm_devcomp *out)
{
    if (!fit || !theta || !out) return STATS_LMM_E_ARG;
    double ldL2, ldRX2, pwrss;
    int rc = factor_at(fit, theta, &ldL2, &ldRX2, &pwrss);
    if (rc) return rc;
    size_t p = fit->p, n = fit->n;
    double *beta = fit->wk2, *b = fit->wk2 + p;
    /* wk2 holds beta then b only when it is large enough; otherwise use a temporary. */
    double *tmp = NULL;
    if (fit->wklen < p + 2 * fit->q) {
        tmp = malloc((p + 2 * fit->q) * sizeof *tmp);
        if (!tmp) return STATS_LMM_E_NOMEM;
        beta = tmp;
        b = tmp + p;
    }
    double *u = b + fit->q;
    solve_coef(fit, beta, u);
    double ussq = 0;
    for (size_t i = 0; i < fit->q; i++) ussq += u[i] * u[i];
    lambda_times(fit, u, b);
    if (stats_design_has_intercept(fit->d)) beta[0] += fit->yshift;
    const double *X = stats_design_X(fit->d), *y = stats_design_y(fit->d);
    double wrss = 0;
    for (size_t i = 0; i < n; i++) {
        double e = y[i];
        for (size_t j = 0; j < p; j++) e -= X[i * p + j] * beta[j];
        for (size_t r = 0; r < fit->nre; r++) {
            const reterm *t = &fit->re[r];
            const double *z = t->Z + i * t->k;
            for (size_t j = 0; j < t->k; j++) e -= z[j] * b[coef_index(fit, r, t->idx[i], j)];
        }
        wrss += (fit->w ? fit->w[i] : 1.0) * e * e;
    }
    free(tmp);
    out->ldL2 = ldL2;
    out->ldRX2 = ldRX2;
    out->wrss = wrss;
    out->ussq = ussq;
    out->pwrss = pwrss;
    out->crit = profiled(fit, ldL2, ldRX2, pwrss);
    out->sigma_ml = sqrt(pwrss / (double)n);
    out->sigma_reml = sqrt(pwrss / (double)(n - p));
    return 0;
}

int stats_lmm_devfun_varpar(const stats_lmm_fit *fit, const double *varpar, double *dev)
{
    if (!fit || !varpar || !dev) return STATS_LMM_E_ARG;
    double sigma = varpar[fit->ntheta];
    if (!(sigma > 0) || !isfinite(sigma)) return STATS_LMM_E_ARG;
    double ldL2, ldRX2, pwrss;
    int rc = factor_at(fit, varpar, &ldL2, &ldRX2, &pwrss);
    if (rc) return rc;
    const double two_pi = 6.283185307179586476925286766559;
    double s2 = sigma * sigma, l2ps = log(two_pi * s2);
    double d = ldL2 + pwrss / s2 + (double)fit->n * l2ps - fit->ldW;
    if (fit->opt.reml) d += ldRX2 - (double)fit->p * l2ps;
    *dev = d;
    return 0;
}

/* vcov = s2 (Lxx Lxx')^-1 from the factored workspace. */
static void vcov_from_factor(const stats_lmm_fit *f, double s2, double *V)
{
    size_t p = f->p, m = f->m;
    double *Li = f->wk2; /* p x p inverse of Lxx, lower */
    memset(Li, 0, p * p * sizeof *Li);
    for (size_t c = 0; c < p; c++) {
        Li[c * p + c] = 1.0 / f->Lm[c * m + c];
        for (size_t i = c + 1; i < p; i++) {
            double s = 0;
            for (size_t k = c; k < i; k++) s -= f->Lm[i * m + k] * Li[k * p + c];
            Li[i * p + c] = s / f->Lm[i * m + i];
        }
    }
    for (size_t a = 0; a < p; a++)
        for (size_t c = 0; c <= a; c++) {
            double s = 0;
            for (size_t k = a; k < p; k++) s += Li[k * p + a] * Li[k * p + c];
            V[a * p + c] = V[c * p + a] = s2 * s;
        }
}

int stats_lmm_vcov_varpar(const stats_lmm_fit *fit, const double *varpar, double *vcov)
{
    if (!fit || !varpar || !vcov) return STATS_LMM_E_ARG;
    double sigma = varpar[fit->ntheta];
    if (!(sigma > 0) || !isfinite(sigma)) return STATS_LMM_E_ARG;
    double a, b, c;
    int rc = factor_at(fit, varpar, &a, &b, &c);
    if (rc) return rc;
    vcov_from_factor(fit, sigma * sigma, vcov);
    return 0;
}

int stats_lmm_profile_fixed_at(const stats_lmm_fit *fit, const double *theta, size_t j, double b, double *dev)
{
    if (!fit || !theta || !dev || j >= fit->p || !isfinite(b)) return STATS_LMM_E_ARG;
    double ldL2, ldRX2, pwrss;
    int rc = factor_at(fit, theta, &ldL2, &ldRX2, &pwrss);
    if (rc) return rc;
    size_t p = fit->p;
    double *tmp = malloc((p + fit->q + p * p) * sizeof *tmp);
    if (!tmp) return STATS_LMM_E_NOMEM;
    double *beta = tmp, *u = tmp + p, *V = tmp + p + fit->q;
    solve_coef(fit, beta, u);
    if (stats_design_has_intercept(fit->d)) beta[0] += fit->yshift;
    vcov_from_factor(fit, 1.0, V);
    double d = b - beta[j], c = V[j * p + j];
    free(tmp);
    if (!(c > 0)) return STATS_LMM_E_NUMERIC;
    double q = pwrss + d * d / c, n = (double)fit->n;
    const double two_pi = 6.283185307179586476925286766559;
    *dev = ldL2 + n * (1 + log(two_pi * q / n)) - fit->ldW;
    return isfinite(*dev) ? 0 : STATS_LMM_E_NUMERIC;
}

size_t stats_lmm_nvarpar(const stats_lmm_fit *fit) { return fit->ntheta + 1; }

int stats_lmm_varpar(const stats_lmm_fit *fit, double *varpar)
{
    if (!fit || !varpar) return STATS_LMM_E_ARG;
    memcpy(varpar, fit->theta, fit->ntheta * sizeof *varpar);
    varpar[fit->ntheta] = fit->sigma;
    return 0;
}

/* ---- optimizer ----------------------------------------------------------------------- */

static int crit_eval(stats_lmm_fit *f, const double *theta, double *out)
{
    double a, b, c;
    f->evals++;
    int rc = factor_at(f, theta, &a, &b, &c);
    if (rc) return rc;
    if (!(c > 0)) return STATS_LMM_E_NUMERIC;
    *out = profiled(f, a, b, c);
    return isfinite(*out) ? 0 : STATS_LMM_E_NUMERIC;
}

/* Interior steps approach a boundary optimum geometrically; this puts diagonal elements
 * below singular_tol exactly on their bound when that does not raise the criterion beyond
 * rounding (all together, else one at a time).  *snapped tells the caller to iterate
 * again from the new point. */
static int snap_to_bounds(stats_lmm_fit *f, double *th, double *tt, double *f0, int *snapped)
{
    size_t m = f->ntheta;
    double tol = 1e-13 * fabs(*f0) + 1e-12;
    int any = 0;
    memcpy(tt, th, m * sizeof *tt);
    for (size_t i = 0; i < m; i++)
        if (f->lower[i] == 0 && th[i] > 0 && th[i] < f->opt.singular_tol) {
            tt[i] = 0;
            any++;
        }
    *snapped = 0;
    if (!any) return 0;
    double fs;
    int rc = crit_eval(f, tt, &fs);
    if (rc && rc != STATS_LMM_E_NUMERIC) return rc;
    if (!rc && fs <= *f0 + tol) {
        memcpy(th, tt, m * sizeof *th);
        *f0 = fs < *f0 ? fs : *f0;
        *snapped = 1;
        return 0;
    }
    if (any == 1) return 0;
    for (size_t i = 0; i < m; i++) {
        if (!(f->lower[i] == 0 && th[i] > 0 && th[i] < f->opt.singular_tol)) continue;
        memcpy(tt, th, m * sizeof *tt);
        tt[i] = 0;
        rc = crit_eval(f, tt, &fs);
        if (rc && rc != STATS_LMM_E_NUMERIC) return rc;
        if (!rc && fs <= *f0 + tol) {
            memcpy(th, tt, m * sizeof *th);
            *f0 = fs < *f0 ? fs : *f0;
            *snapped = 1;
        }
    }
    return 0;
}

/* The optimiser in GSL's shape (gsl_multimin: alloc, set, iterate, test): the workspace of
 * one descent, the criterion at the current theta (f->theta) in f0. */
typedef struct descent {
    stats_lmm_fit *f;
    size_t m;
    double *g, *H, *A, *V, *w, *d, *tt, *h;
    size_t *ix;
    double f0;
} descent;

static void descent_free(descent *s)
{
    free(s->g); free(s->H); free(s->A); free(s->V); free(s->w); free(s->d); free(s->tt); free(s->h); free(s->ix);
}

static int descent_alloc(descent *s, stats_lmm_fit *f)
{
    size_t m = f->ntheta;
    *s = (descent){.f = f, .m = m, .f0 = HUGE_VAL};
    s->g = malloc(m * sizeof *s->g);
    s->H = malloc(m * m * sizeof *s->H);
    s->A = malloc(m * m * sizeof *s->A);
    s->V = malloc(m * m * sizeof *s->V);
    s->w = malloc(m * sizeof *s->w);
    s->d = malloc(m * sizeof *s->d);
    s->tt = malloc(m * sizeof *s->tt);
    s->h = malloc(m * sizeof *s->h);
    s->ix = malloc(m * sizeof *s->ix);
    if (!s->g || !s->H || !s->A || !s->V || !s->w || !s->d || !s->tt || !s->h || !s->ix) {
        descent_free(s);
        return STATS_LMM_E_NOMEM;
    }
    return 0;
}

/* The criterion at the current theta. */
static int descent_set(descent *s) { return crit_eval(s->f, s->f->theta, &s->f0); }

/* One iteration: the gradient and Hessian, the test of the projected gradient, and the
 * step.  Sets f->conv.converged (with its message) when one of the three stopping rules
 * holds: projected gradient below gtol, a step below xtol, or no decrease at all. */
static int descent_iterate(descent *ds)
{
    stats_lmm_fit *f = ds->f;
    size_t m = ds->m;
    double *th = f->theta, *lo = f->lower, *g = ds->g, *H = ds->H, *A = ds->A, *V = ds->V, *w = ds->w, *d = ds->d;
    double *tt = ds->tt, *h = ds->h, f0 = ds->f0;
    size_t *ix = ds->ix;
    int rc = 0;
    /* gradient (step h) and Hessian (step 10 h): the criterion is defined on both
     * sides of the bounds, so central differences are used everywhere. */
    for (size_t i = 0; i < m; i++) h[i] = f->opt.fd_step * fmax(fabs(th[i]), 0.1);
    for (size_t i = 0; i < m; i++) {
        double fp, fm, hp, hm, hh = 10 * h[i];
        memcpy(tt, th, m * sizeof *tt);
        tt[i] = th[i] + h[i];
        if ((rc = crit_eval(f, tt, &fp))) return rc;
        tt[i] = th[i] - h[i];
        if ((rc = crit_eval(f, tt, &fm))) return rc;
        g[i] = (fp - fm) / (2 * h[i]);
        tt[i] = th[i] + hh;
        if ((rc = crit_eval(f, tt, &hp))) return rc;
        tt[i] = th[i] - hh;
        if ((rc = crit_eval(f, tt, &hm))) return rc;
        H[i * m + i] = (hp - 2 * f0 + hm) / (hh * hh);
    }
    for (size_t i = 0; i < m; i++)
        for (size_t j = 0; j < i; j++) {
            double hi = 10 * h[i], hj = 10 * h[j], v[4];
            static const int sg[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
            for (int s = 0; s < 4; s++) {
                memcpy(tt, th, m * sizeof *tt);
                tt[i] += sg[s][0] * hi;
                tt[j] += sg[s][1] * hj;
                if ((rc = crit_eval(f, tt, &v[s]))) return rc;
            }
            H[i * m + j] = H[j * m + i] = (v[0] - v[1] - v[2] + v[3]) / (4 * hi * hj);
        }
    size_t nf = 0;
    double pg = 0, thmax = 0;
    for (size_t i = 0; i < m; i++) {
        thmax = fmax(thmax, fabs(th[i]));
        if (th[i] <= lo[i] && g[i] > 0) continue;
        ix[nf++] = i;
        pg = fmax(pg, fabs(g[i]));
    }
    f->conv.max_grad = pg;
    if (pg <= f->opt.gtol) {
        f->conv.converged = 1;
        f->conv.message = "projected gradient below gtol";
        return 0;
    }
    for (size_t a = 0; a < nf; a++)
        for (size_t c = 0; c < nf; c++) A[a * nf + c] = H[ix[a] * m + ix[c]];
    /* the free elements are few: the O(n^3) sweeps cost nothing next to the evaluations */
    stats_eigen_jacobi(nf, A, w, V, 1e-30);
    double wmax = 0;
    for (size_t k = 0; k < nf; k++) wmax = fmax(wmax, fabs(w[k]));
    double floor_w = fmax(wmax * 1e-10, 1e-300);
    /* d = -sum_k (v_k'g / |w_k|) v_k, plus escape along negative curvature at a saddle */
    for (size_t a = 0; a < nf; a++) d[a] = 0;
    size_t kneg = nf;
    double wneg = 0;
    for (size_t k = 0; k < nf; k++) {
        double vg = 0;
        for (size_t a = 0; a < nf; a++) vg += V[a * nf + k] * g[ix[a]];
        double coef = -vg / fmax(fabs(w[k]), floor_w);
        for (size_t a = 0; a < nf; a++) d[a] += coef * V[a * nf + k];
        if (w[k] < -1e-8 * wmax && w[k] < wneg) {
            wneg = w[k];
            kneg = k;
        }
    }
    double dn = 0;
    for (size_t a = 0; a < nf; a++) dn = fmax(dn, fabs(d[a]));
    int curved = kneg < nf;
    if (curved) {
        double vg = 0, vb = 0;
        for (size_t a = 0; a < nf; a++) {
            vg += V[a * nf + kneg] * g[ix[a]];
            if (th[ix[a]] <= lo[ix[a]]) vb += V[a * nf + kneg];
        }
        double sgn = vg < 0 ? 1 : vg > 0 ? -1 : (vb >= 0 ? 1 : -1);
        double len = fmax(dn, 1e-2 * (1 + thmax));
        for (size_t a = 0; a < nf; a++) d[a] += sgn * len * V[a * nf + kneg];
    }
    /* a step longer than the parameters themselves is not trusted at once */
    dn = 0;
    for (size_t a = 0; a < nf; a++) dn = fmax(dn, fabs(d[a]));
    double cap = 1 + thmax, t = dn > cap ? cap / dn : 1.0;
    int accepted = 0, tiny = 0;
    for (int tries = 0; tries < 60; tries++, t *= 0.5) {
        /* Stop short of the bounds (nine tenths of the way): a step taken far from
         * the optimum must not park a variance at zero, where the gradient may hold it
         * at a poor boundary point.  Boundary optima are reached by snap_to_bounds. */
        double tau = 1.0;
        for (size_t a = 0; a < nf; a++) {
            size_t i = ix[a];
            if (th[i] + t * d[a] < lo[i] && th[i] > lo[i])
                tau = fmin(tau, 0.9 * (th[i] - lo[i]) / (-t * d[a]));
        }
        memcpy(tt, th, m * sizeof *tt);
        for (size_t a = 0; a < nf; a++) {
            size_t i = ix[a];
            tt[i] = th[i] + t * tau * d[a];
            if (tt[i] < lo[i]) tt[i] = lo[i];
        }
        double step = 0;
        for (size_t i = 0; i < m; i++) step = fmax(step, fabs(tt[i] - th[i]));
        if (step <= f->opt.xtol * (1 + thmax)) {
            tiny = 1;
            break;
        }
        double ft;
        rc = crit_eval(f, tt, &ft);
        if (rc == STATS_LMM_E_NUMERIC) {
            rc = 0;
            ft = HUGE_VAL;
        } else if (rc) {
            return rc;
        }
        if (ft < f0) {
            accepted = 1;
            memcpy(th, tt, m * sizeof *th);
            f0 = ds->f0 = ft;
            /* a full Newton step that barely moved: quadratic convergence is done */
            if (t == 1.0 && !curved && step <= 1e3 * f->opt.xtol * (1 + thmax)) tiny = 1;
            break;
        }
    }
    if (tiny) {
        f->conv.converged = 1;
        f->conv.message = "relative step below xtol";
    } else if (!accepted) {
        /* No decrease along the whole path: the noise floor of the criterion. */
        f->conv.converged = 1;
        f->conv.message = "no further decrease at the noise floor of the criterion";
    }
    return 0;
}

/* Projected modified Newton iteration on central differences.  A diagonal element at its
 * bound whose gradient points outwards is held fixed; the Hessian of the free elements is
 * made positive definite by taking absolute eigenvalues, and a direction of negative
 * curvature is followed when the gradient vanishes along it (a saddle: a variance at
 * exactly zero with the optimum inside).  Steps stop short of the bounds and are halved
 * until the criterion decreases; at convergence snap_to_bounds puts vanishing variances
 * exactly at zero and the iteration resumes from there, so boundary optima are exact. */
static int descend(stats_lmm_fit *f, double *fout, size_t *iters)
{
    size_t m = f->ntheta;
    descent s;
    int rc = descent_alloc(&s, f);
    if (rc) return rc;
    if ((rc = descent_set(&s))) goto out;
    for (int round = 0; round < 8; round++) {
        f->conv.converged = 0;
        f->conv.message = "iteration limit reached";
        for (size_t it = 0; it < f->opt.max_iter && !f->conv.converged; it++) {
            f->conv.iterations = ++*iters;
            if (f->evals + 2 * m * m + 2 * m + 64 > f->opt.max_eval) {
                f->conv.message = "evaluation limit reached";
                break;
            }
            if ((rc = descent_iterate(&s))) goto out;
        }
        if (!f->conv.converged) break;
        int snapped = 0;
        if ((rc = snap_to_bounds(f, f->theta, s.tt, &s.f0, &snapped))) goto out;
        if (!snapped) break;
    }
    *fout = s.f0;
out:
    descent_free(&s);
    return rc;
}

/* Descends from lme4's start (1 on the diagonal, 0 elsewhere).  The criterion is not
 * convex: a fit that ends with a variance at zero may sit in a poor boundary minimum, so
 * it is restarted once with those diagonal elements back at 1, and the lower of the two
 * optima is kept. */
static int optimize(stats_lmm_fit *f)
{
    size_t m = f->ntheta, iters = 0;
    double f0 = HUGE_VAL;
    int rc = descend(f, &f0, &iters);
    if (rc) return rc;
    int sing = 0;
    for (size_t i = 0; i < m; i++)
        if (f->lower[i] == 0 && f->theta[i] == 0) sing = 1;
    if (sing && f->conv.converged) {
        double *keep = malloc(m * sizeof *keep);
        if (!keep) return STATS_LMM_E_NOMEM;
        memcpy(keep, f->theta, m * sizeof *keep);
        stats_lmm_convergence ck = f->conv;
        for (size_t i = 0; i < m; i++)
            if (f->lower[i] == 0 && f->theta[i] == 0) f->theta[i] = 1.0;
        double f1 = HUGE_VAL;
        rc = descend(f, &f1, &iters);
        if (rc) {
            free(keep);
            return rc;
        }
        if (!(f->conv.converged && f1 < f0 - 1e-12 * (1 + fabs(f0)))) {
            memcpy(f->theta, keep, m * sizeof *keep);
            f->conv = ck;
        }
        free(keep);
    }
    f->conv.iterations = iters;
    return 0;
}

/* ---- results ------------------------------------------------------------------------- */

static int finish(stats_lmm_fit *f)
{
    double ldL2, ldRX2, pwrss;
    int rc = factor_at(f, f->theta, &ldL2, &ldRX2, &pwrss);
    if (rc) return rc;
    size_t n = f->n, p = f->p, K = f->K, q2 = f->q2;
    f->ldL2 = ldL2;
    f->ldRX2 = ldRX2;
    f->pwrss = pwrss;
    f->crit = profiled(f, ldL2, ldRX2, pwrss);
    double s2 = pwrss / (double)(f->opt.reml ? n - p : n);
    f->sigma = sqrt(s2);
    solve_coef(f, f->beta, f->u);
    if (stats_design_has_intercept(f->d)) f->beta[0] += f->yshift;
    lambda_times(f, f->u, f->b);
    vcov_from_factor(f, s2, f->vcov);
    f->singular = 0;
    for (size_t i = 0; i < f->ntheta; i++)
        if (f->lower[i] == 0 && f->theta[i] < f->opt.singular_tol) f->singular = 1;
    /* Sigma per term and the VarCorr rows. */
    size_t row = 0;
    for (size_t r = 0; r < f->nre; r++) {
        const reterm *t = &f->re[r];
        const double *T = f->T + t->t_off;
        double *Sg = f->Sigma + t->t_off;
        size_t k = t->k;
        for (size_t a = 0; a < k; a++)
            for (size_t c = 0; c < k; c++) {
                double s = 0;
                for (size_t e = 0; e <= (a < c ? a : c); e++) s += T[a * k + e] * T[c * k + e];
                Sg[a * k + c] = s2 * s;
            }
        for (size_t c = 0; c < k; c++)
            for (size_t a = c; a < k; a++) {
                stats_lmm_varcorr_row *v = &f->vc[row++];
                v->grp = stats_design_re_name(f->d, r);
                v->var1 = stats_design_re_colname(f->d, r, c);
                v->var2 = a == c ? NULL : stats_design_re_colname(f->d, r, a);
                v->vcov = Sg[a * k + c];
                if (a == c) {
                    v->sdcor = sqrt(Sg[a * k + a]);
                } else {
                    double den = sqrt(Sg[a * k + a] * Sg[c * k + c]);
                    v->sdcor = den > 0 ? Sg[a * k + c] / den : NAN;
                }
            }
    }
    f->vc[row] = (stats_lmm_varcorr_row){"Residual", NULL, NULL, s2, f->sigma};
    /* Conditional SDs: diagonal of s2 Lambda (Lambda'Z'Z Lambda + I)^-1 Lambda'.  For a
     * block-1 level, (A^-1)_gg = Lg^-T (I + E'E) Lg^-1 with E = L22^-1 C12_g'; for a dense
     * block, (A^-1)_bb = X'X with X = L22^-1 [columns of the block]; both solves are
     * sparse, so this costs what the envelope costs. */
    size_t kd = 1;
    for (size_t r = 0; r < f->nre; r++)
        if (!f->re[r].block1 && f->re[r].k > kd) kd = f->re[r].k;
    size_t wx = K > kd ? K : kd;
    double *X = calloc(q2 ? q2 * wx : 1, sizeof *X);
    double *P = malloc(K * K * sizeof *P), *Q = malloc(K * K * sizeof *Q);
    double *Mb = malloc(kd * kd * sizeof *Mb), *w = malloc(K * sizeof *w);
    if (!X || !P || !Q || !Mb || !w) {
        free(X); free(P); free(Q); free(Mb); free(w);
        return STATS_LMM_E_NOMEM;
    }
    for (size_t g = 0; g < f->l1; g++) {
        for (size_t a = 0; a < K; a++)
            for (size_t c = 0; c < K; c++) Q[a * K + c] = a == c ? 1.0 : 0.0;
        if (q2 && f->c1off[g + 1] > f->c1off[g]) {
            size_t base = f->c1off[g], cg = f->c1off[g + 1] - base;
            const size_t *cols = f->c1col + base;
            const double *C12 = f->C12 + K * base;
            for (size_t q = 0; q < cg; q++)
                for (size_t c = 0; c < K; c++) X[cols[q] * K + c] = C12[c * cg + q];
            size_t last = env_fwd_sparse(f, f->L22, X, K, cols[0]);
            for (size_t i = cols[0]; i <= last; i++)
                for (size_t a = 0; a < K; a++)
                    for (size_t c = 0; c < K; c++) Q[a * K + c] += X[i * K + a] * X[i * K + c];
            memset(X + cols[0] * K, 0, (last - cols[0] + 1) * K * sizeof *X);
        }
        const double *Lg = f->L1 + g * K * K;
        memset(P, 0, K * K * sizeof *P);
        for (size_t a = 0; a < K; a++) P[a * K + a] = 1;
        fwd_solve(Lg, K, P, K, K);
        for (size_t a = 0; a < K; a++) {
            /* (Lam1 P' Q P Lam1')_aa = w'Qw with w = P Lam1' e_a */
            for (size_t c = 0; c < K; c++) {
                double t = 0;
                for (size_t e = 0; e < K; e++) t += P[c * K + e] * f->Lam1[a * K + e];
                w[c] = t;
            }
            double t = 0;
            for (size_t c = 0; c < K; c++)
                for (size_t e = 0; e < K; e++) t += w[c] * Q[c * K + e] * w[e];
            f->condsd[g * K + a] = sqrt(s2 * t);
        }
    }
    for (size_t bl = 0; bl < f->nblk2; bl++) {
        const reterm *t = &f->re[f->blk_term[bl]];
        const double *T = f->T + t->t_off;
        size_t k = t->k, c0 = f->blk_start[bl];
        for (size_t j = 0; j < k; j++) X[(c0 + j) * k + j] = 1.0;
        size_t last = env_fwd_sparse(f, f->L22, X, k, c0);
        for (size_t a = 0; a < k; a++)
            for (size_t c = 0; c < k; c++) {
                double v = 0;
                for (size_t i = c0; i <= last; i++) v += X[i * k + a] * X[i * k + c];
                Mb[a * k + c] = v;
            }
        memset(X + c0 * k, 0, (last - c0 + 1) * k * sizeof *X);
        for (size_t a = 0; a < k; a++) {
            double v = 0;
            for (size_t c = 0; c <= a; c++)
                for (size_t e = 0; e <= a; e++) v += T[a * k + c] * Mb[c * k + e] * T[a * k + e];
            f->condsd[f->l1 * K + c0 + a] = sqrt(s2 * v);
        }
    }
    free(X); free(P); free(Q); free(Mb); free(w);
    return 0;
}

static int map_design_status(int st)
{
    switch (st) {
    case STATS_DESIGN_E_NOMEM: return STATS_LMM_E_NOMEM;
    case STATS_DESIGN_E_ARG: return STATS_LMM_E_ARG;
    case STATS_DESIGN_E_EMPTY: return STATS_LMM_E_EMPTY;
    case STATS_DESIGN_E_NO_COLUMN: return STATS_LMM_E_NO_COLUMN;
    case STATS_DESIGN_E_OUTCOME_TEXT: return STATS_LMM_E_OUTCOME_TEXT;
    case STATS_DESIGN_E_CONSTANT_OUTCOME: return STATS_LMM_E_CONSTANT_OUTCOME;
    case STATS_DESIGN_E_RANK: return STATS_LMM_E_RANK;
    case STATS_DESIGN_E_ONE_LEVEL: return STATS_LMM_E_ONE_LEVEL;
    default: return STATS_LMM_E_DATA;
    }
}

static int fit_run(stats_lmm_fit *f, stats_lmm_error *err)
{
    int rc = fit_setup(f, err);
    if (rc) return rc;
    rc = optimize(f);
    if (rc == STATS_LMM_E_NOMEM) return seterr(err, rc, "out of memory");
    if (rc) return seterr(err, rc, "factorization failed during optimization");
    f->conv.evaluations = f->evals;
    rc = finish(f);
    if (rc == STATS_LMM_E_NOMEM) return seterr(err, rc, "out of memory");
    if (rc) return seterr(err, rc, "factorization failed at the optimum");
    if (!f->conv.converged)
        return seterr(err, STATS_LMM_E_NO_CONVERGENCE, "optimizer stopped: %s", f->conv.message);
    return 0;
}

int stats_lmm_fit_design(const stats_design *d, const stats_lmm_options *opt, stats_lmm_fit **out, stats_lmm_error *err)
{
    return stats_lmm_fit_design_weighted(d, NULL, opt, out, err);
}

int stats_lmm_fit_design_weighted(const stats_design *d, const double *w, const stats_lmm_options *opt, stats_lmm_fit **out,
                            stats_lmm_error *err)
{
    if (err) {
        err->pos = 0;
        err->msg[0] = 0;
    }
    if (!out) return STATS_LMM_E_ARG;
    *out = NULL;
    if (!d) return seterr(err, STATS_LMM_E_ARG, "NULL design");
    size_t n = stats_design_n(d);
    for (size_t i = 0; w && i < n; i++)
        if (!(w[i] > 0) || !isfinite(w[i]))
            return seterr(err, STATS_LMM_E_DATA, "weight %g at row %zu is not positive and finite", w[i], i + 1);
    stats_lmm_fit *f = calloc(1, sizeof *f);
    if (!f) return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
    f->d = d;
    if (w) {
        if (!(f->w = malloc((n ? n : 1) * sizeof *f->w))) {
            free(f);
            return seterr(err, STATS_LMM_E_NOMEM, "out of memory");
        }
        memcpy(f->w, w, n * sizeof *f->w);
        for (size_t i = 0; i < n; i++) f->ldW += log(w[i]);
    }
    if (opt) f->opt = *opt;
    else stats_lmm_options_default(&f->opt);
    int rc = fit_run(f, err);
    if (rc && rc != STATS_LMM_E_NO_CONVERGENCE) {
        stats_lmm_free(f);
        return rc;
    }
    *out = f;
    return rc;
}

int stats_lmm_fit_formula(const char *formula_text, const stats_design_frame *fr, const stats_lmm_options *opt,
                    stats_lmm_fit **out, stats_lmm_error *err)
{
    if (err) {
        err->pos = 0;
        err->msg[0] = 0;
    }
    if (!out) return STATS_LMM_E_ARG;
    *out = NULL;
    if (!formula_text || !fr) return seterr(err, STATS_LMM_E_ARG, "NULL argument");
    stats_formula *fo = NULL;
    stats_formula_error fe;
    int st = stats_formula_parse(formula_text, &fo, &fe);
    if (st) {
        if (err) {
            err->pos = fe.pos;
            snprintf(err->msg, sizeof err->msg, "%s", fe.msg);
        }
        return st == STATS_FORMULA_E_NOMEM ? STATS_LMM_E_NOMEM
             : st == STATS_FORMULA_E_UNSUPPORTED ? STATS_LMM_E_UNSUPPORTED : STATS_LMM_E_PARSE;
    }
    if (fo->nranef == 0) {
        stats_formula_free(fo);
        return seterr(err, STATS_LMM_E_NO_RANEF, "no random-effects term: write (1 | group)");
    }
    stats_design *d = NULL;
    stats_design_error de;
    st = stats_design_build(fo, fr, &d, &de);
    if (st) {
        stats_formula_free(fo);
        return seterr(err, map_design_status(st), "%s", de.msg);
    }
    stats_lmm_fit *f = NULL;
    int rc = stats_lmm_fit_design(d, opt, &f, err);
    if (!f) {
        stats_design_free(d);
        stats_formula_free(fo);
        return rc;
    }
    f->own_d = d;
    f->own_f = fo;
    *out = f;
    return rc;
}

/* ---- accessors ----------------------------------------------------------------------- */

const stats_design *stats_lmm_design(const stats_lmm_fit *fit) { return fit->d; }
size_t stats_lmm_n(const stats_lmm_fit *fit) { return fit->n; }
size_t stats_lmm_p(const stats_lmm_fit *fit) { return fit->p; }
const double *stats_lmm_X(const stats_lmm_fit *fit) { return stats_design_X(fit->d); }
const double *stats_lmm_y(const stats_lmm_fit *fit) { return stats_design_y(fit->d); }
const char *stats_lmm_fixef_name(const stats_lmm_fit *fit, size_t j) { return stats_design_colname(fit->d, j); }
int stats_lmm_reml(const stats_lmm_fit *fit) { return fit->opt.reml; }
const double *stats_lmm_weights(const stats_lmm_fit *fit) { return fit->w; }
const stats_lmm_options *stats_lmm_options_used(const stats_lmm_fit *fit) { return &fit->opt; }
const double *stats_lmm_beta(const stats_lmm_fit *fit) { return fit->beta; }
const double *stats_lmm_vcov(const stats_lmm_fit *fit) { return fit->vcov; }
double stats_lmm_se(const stats_lmm_fit *fit, size_t j)
{
    return j < fit->p ? sqrt(fit->vcov[j * fit->p + j]) : NAN;
}
size_t stats_lmm_ntheta(const stats_lmm_fit *fit) { return fit->ntheta; }
const double *stats_lmm_theta(const stats_lmm_fit *fit) { return fit->theta; }
const char *stats_lmm_theta_name(const stats_lmm_fit *fit, size_t i)
{
    return i < fit->ntheta ? fit->theta_names[i] : NULL;
}
double stats_lmm_theta_lower(const stats_lmm_fit *fit, size_t i) { return i < fit->ntheta ? fit->lower[i] : NAN; }
double stats_lmm_sigma(const stats_lmm_fit *fit) { return fit->sigma; }
double stats_lmm_sigma2(const stats_lmm_fit *fit) { return fit->sigma * fit->sigma; }
double stats_lmm_criterion(const stats_lmm_fit *fit) { return fit->crit; }
double stats_lmm_loglik(const stats_lmm_fit *fit) { return -0.5 * fit->crit; }
size_t stats_lmm_loglik_df(const stats_lmm_fit *fit) { return fit->p + fit->ntheta + 1; }
double stats_lmm_aic(const stats_lmm_fit *fit) { return fit->crit + 2.0 * (double)stats_lmm_loglik_df(fit); }
double stats_lmm_bic(const stats_lmm_fit *fit)
{
    return fit->crit + log((double)fit->n) * (double)stats_lmm_loglik_df(fit);
}
int stats_lmm_singular(const stats_lmm_fit *fit) { return fit->singular; }
const stats_lmm_convergence *stats_lmm_convergence_info(const stats_lmm_fit *fit) { return &fit->conv; }
size_t stats_lmm_nvarcorr(const stats_lmm_fit *fit) { return fit->nvc; }
int stats_lmm_varcorr(const stats_lmm_fit *fit, size_t i, stats_lmm_varcorr_row *row)
{
    if (!fit || !row || i >= fit->nvc) return STATS_LMM_E_ARG;
    *row = fit->vc[i];
    return 0;
}
size_t stats_lmm_ngroupfactors(const stats_lmm_fit *fit) { return fit->ngf; }
const char *stats_lmm_groupfactor_name(const stats_lmm_fit *fit, size_t i) { return i < fit->ngf ? fit->gf_name[i] : NULL; }
size_t stats_lmm_groupfactor_nlevels(const stats_lmm_fit *fit, size_t i) { return i < fit->ngf ? fit->gf_nl[i] : 0; }
size_t stats_lmm_nre(const stats_lmm_fit *fit) { return fit->nre; }
const char *stats_lmm_re_group(const stats_lmm_fit *fit, size_t r) { return stats_design_re_group(fit->d, r); }
const char *stats_lmm_re_name(const stats_lmm_fit *fit, size_t r) { return stats_design_re_name(fit->d, r); }
size_t stats_lmm_re_nlevels(const stats_lmm_fit *fit, size_t r) { return stats_design_re_nlevels(fit->d, r); }
const char *stats_lmm_re_level(const stats_lmm_fit *fit, size_t r, size_t l) { return stats_design_re_level(fit->d, r, l); }
const size_t *stats_lmm_re_index(const stats_lmm_fit *fit, size_t r) { return stats_design_re_index(fit->d, r); }
size_t stats_lmm_re_k(const stats_lmm_fit *fit, size_t r) { return stats_design_re_k(fit->d, r); }
const double *stats_lmm_re_Z(const stats_lmm_fit *fit, size_t r) { return stats_design_re_Z(fit->d, r); }
const char *stats_lmm_re_colname(const stats_lmm_fit *fit, size_t r, size_t j) { return stats_design_re_colname(fit->d, r, j); }
const double *stats_lmm_re_sigma(const stats_lmm_fit *fit, size_t r)
{
    return r < fit->nre ? fit->Sigma + fit->re[r].t_off : NULL;
}
int stats_lmm_ranef(const stats_lmm_fit *fit, size_t r, size_t l, size_t j, double *condval, double *condsd)
{
    if (!fit || r >= fit->nre || l >= fit->re[r].nl || j >= fit->re[r].k) return STATS_LMM_E_ARG;
    size_t c = coef_index(fit, r, l, j);
    if (condval) *condval = fit->b[c];
    if (condsd) *condsd = fit->condsd[c];
    return 0;
}
