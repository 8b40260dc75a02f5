/* ddf.h - denominator degrees of freedom and Type III F tests for a fitted linear mixed
 * model (MODEL.md section 9: Satterthwaite as lmerTest, Kenward-Roger as pbkrtest,
 * containment as SAS PROC MIXED DDFM=CONTAIN).
 *
 * A leaf module: it sees the fit only through the plain data and the two callbacks of
 * stats_ddf_model, filled by the caller from the fitter (lmm.h).  Three methods:
 *
 *  - Satterthwaite (Kuznetsova, Brockhoff & Christensen 2017, lmerTest 3.1): with
 *    varpar = (theta, sigma), A = 2 H^+ where H is the Hessian of the deviance in varpar
 *    (H^+: pseudo-inverse over eigenvalues > 1e-8, as lmerTest) and J_i = d vcov(beta) /
 *    d varpar_i; a contrast l has df = 2 (l'Cl)^2 / (g'Ag), g_i = l'J_i l.  Both derivatives
 *    are numerical, by numDeriv's Richardson scheme with the defaults lmerTest gets
 *    (hessian: first step 0.1 |x|, jacobian: 1e-4 |x|, 1e-4 where x is near 0; four
 *    halvings), so the df agree with lmerTest's to about 3e-8 on the reference fits.  Multi-df tests follow lmerTest's contestMD:
 *    eigen-decomposition of LCL', one t statistic and one df (nu_m) per direction, and the
 *    F df 2E / (E - q), E = sum nu_m / (nu_m - 2) (2 when some nu_m <= 2).
 *    At a boundary fit (a variance at 0) the deviance is even in the vanishing theta, so
 *    central differences give exactly zero gradient for it and the df come from the other
 *    parameters, as in lmerTest (Dyestuff2: 29 = n - p).  The devfun callback must
 *    therefore accept negative diagonal theta values (theta - h with h = 1e-4).
 *  - Kenward-Roger (Kenward & Roger 1997; pbkrtest 0.5 vcovAdj and Lb_ddf / KRmodcomp):
 *    covariance parameters are the lower-triangle elements of each term's Sigma_t and
 *    sigma^2, G_r = dV/dparameter_r.  REML fits only.  V is handled block by block: the
 *    connected components of observations linked by shared random-effect levels (one per
 *    group for a single grouping factor, one for crossed factors), each through the
 *    Woodbury identity in its random-effect columns, so work is linear in n for nested
 *    designs.  A block with more than STATS_DDF_KR_MAX_BLOCK_COLS columns or
 *    STATS_DDF_KR_MAX_BLOCK_CELLS observation x column cells is refused (STATS_DDF_E_TOO_LARGE).
 *  - Containment (SAS DDFM=CONTAIN; see stats_ddf_contain).
 *
 * Matrices are flat row-major double arrays; nothing here prints, exits or keeps global
 * state.  Opaque handles own copies of what they need, so the stats_ddf_model (and the fit behind
 * its callbacks) need only live through the _alloc call.
 */
#ifndef PITCHLAB_DDF_H
#define PITCHLAB_DDF_H

#include <stddef.h>

#define STATS_DDF_KR_MAX_BLOCK_COLS 3000
#define STATS_DDF_KR_MAX_BLOCK_CELLS 4000000u
/* Containment with more than one grouping factor builds [X Z] densely: at most this many
 * cells (n x columns). */
#define STATS_DDF_CONTAIN_MAX_CELLS 20000000u

typedef enum stats_ddf_status {
    STATS_DDF_OK = 0,
    STATS_DDF_E_ARG,         /* NULL pointer, zero size, index out of range, non-finite input */
    STATS_DDF_E_NOMEM,       /* allocation failed */
    STATS_DDF_E_CALLBACK,    /* devfun_vp or vcov_vp returned an error */
    STATS_DDF_E_NOTREML,     /* Kenward-Roger asked of an ML fit */
    STATS_DDF_E_TOO_LARGE,   /* unsupported: a block or [X Z] above the named size caps */
    STATS_DDF_E_SINGULAR,    /* a matrix that must be positive definite is not (e.g. L C L') */
    STATS_DDF_E_NUMERIC,     /* a derivative or statistic came out non-finite */
    STATS_DDF_STATUS_COUNT
} stats_ddf_status;

/* Message for a status code; never NULL ("unknown status" for codes out of range). */
const char *stats_ddf_strerror(int status);

/* lmerTest's devfun_vp: the (RE)ML deviance at varpar = (theta..., sigma), not profiled. */
typedef int (*stats_ddf_devfun_fn)(void *ctx, const double *varpar, double *dev);
/* vcov(beta) at varpar, p x p row-major, written into the caller's array. */
typedef int (*stats_ddf_vcov_fn)(void *ctx, const double *varpar, double *vcov);

/* One random-effects term as lme4 builds it: k columns per level, ngroups levels. */
typedef struct stats_ddf_reterm {
    size_t k;              /* columns of the term (1 for a random intercept) */
    size_t ngroups;        /* levels of its grouping factor */
    const size_t *level;   /* n: level index (0..ngroups-1) of each observation */
    const double *z;       /* n x k: the term's model-matrix values per observation */
    const double *sigma;   /* k x k: fitted covariance matrix of the term, data units */
} stats_ddf_reterm;

/* A fitted model as the inference methods see it.  All arrays are borrowed. */
typedef struct stats_ddf_model {
    size_t n, p;
    const double *x;       /* n x p fixed-effects model matrix */
    const double *beta;    /* p */
    const double *vcov;    /* p x p: sigma^2 (X'V^-1 X)^-1 at the fit */
    int reml;              /* nonzero for a REML fit */
    double sigma2;         /* residual variance */
    /* Satterthwaite: */
    size_t nvarpar;        /* ntheta + 1 */
    const double *varpar;  /* (theta..., sigma) at the optimum */
    stats_ddf_devfun_fn devfun_vp;
    stats_ddf_vcov_fn vcov_vp;
    void *ctx;             /* passed to both callbacks */
    /* Kenward-Roger and containment: */
    size_t nterms;
    const stats_ddf_reterm *terms;
} stats_ddf_model;

/* A t test of one contrast l'beta = 0. */
typedef struct stats_ddf_ttest {
    double estimate, se, df, t, p;
} stats_ddf_ttest;

/* An F test of L beta = 0 in lmerTest's anova layout; sum_sq = F sigma^2 num_df. */
typedef struct stats_ddf_ftest {
    double sum_sq, mean_sq, num_df, den_df, f_value, p_value;
    double f_scaling;      /* Kenward-Roger's F scaling (1 for the other methods) */
} stats_ddf_ftest;

/* A fixed-effect model term: the coefficients of beta that belong to it, the variables it
 * is made of (e.g. {"recipe", "temp"} for recipe:temp, none for the intercept; used by
 * containment and stats_ddf_type3_contrasts), which of them are numeric (NULL: none), and
 * optionally the contrast matrix to test for it (L, nrows x p, as stats_ddf_type3_contrasts
 * fills; for the caller's ddf_*_ftest). */
typedef struct stats_ddf_term {
    const char *name;
    size_t ncoef;
    const size_t *coef;
    size_t nvars;
    const char *const *vars;
    const unsigned char *numeric;
    const double *L;
    size_t nrows;
} stats_ddf_term;

/* ---- Satterthwaite ------------------------------------------------------------------ */
typedef struct stats_ddf_satt stats_ddf_satt;

/* Evaluates the Hessian of devfun_vp and the Jacobian of vcov_vp at m->varpar and keeps
 * what the df need (copies of beta and vcov included).  Reads p, beta, vcov, sigma2 (for
 * the ANOVA sums of squares), nvarpar, varpar and the callbacks; not n, x or the terms.
 * Costs 1 + 4 nvarpar^2 + 4 nvarpar deviance and 8 nvarpar vcov evaluations.  On success *out is a new handle owned by
 * the caller (stats_ddf_satt_free).  Errors: STATS_DDF_E_ARG, STATS_DDF_E_NOMEM, STATS_DDF_E_CALLBACK (the
 * callback's status is not kept), STATS_DDF_E_NUMERIC (a non-finite derivative). */
int stats_ddf_satt_alloc(const stats_ddf_model *m, stats_ddf_satt **out) __attribute__((warn_unused_result));
void stats_ddf_satt_free(stats_ddf_satt *s);

/* Eigenvalues of the Hessian that lmerTest warns about: below -1e-8 (the model did not
 * converge) and within 1e-8 of zero.  Either pointer may be NULL. */
void stats_ddf_satt_hessian_notes(const stats_ddf_satt *s, size_t *nnegative, size_t *nzero);
/* A = 2 H^+ (nvarpar x nvarpar), owned by the handle. */
const double *stats_ddf_satt_vcov_varpar(const stats_ddf_satt *s);

/* t test of l'beta (l: p values) with the unadjusted vcov and its Satterthwaite df.
 * df = +INFINITY when l'Cl does not depend on the variance parameters (g'Ag = 0). */
int stats_ddf_satt_contrast(const stats_ddf_satt *s, const double *l, stats_ddf_ttest *out) __attribute__((warn_unused_result));
/* The df of l alone, in the callback shape contrast.h takes (ctx is a const stats_ddf_satt *). */
int stats_ddf_satt_df(void *ctx, const double *l, double *df) __attribute__((warn_unused_result));
/* F test of L beta = 0, L q x p, as lmerTest's contestMD (rank-deficient L: the test is on
 * its q' positive-variance directions, num_df = q').  STATS_DDF_E_SINGULAR when L C L' is 0. */
int stats_ddf_satt_ftest(const stats_ddf_satt *s, const double *L, size_t q, stats_ddf_ftest *out) __attribute__((warn_unused_result));

/* ---- Kenward-Roger ------------------------------------------------------------------ */
typedef struct stats_ddf_kr stats_ddf_kr;

/* Computes pbkrtest's adjusted covariance of beta and keeps the P_r, W matrices the df
 * need.  Needs n, p, x, beta, vcov, reml (STATS_DDF_E_NOTREML if 0), sigma2 and the terms.  On
 * success *out is a new handle owned by the caller (stats_ddf_kr_free).  STATS_DDF_E_TOO_LARGE above
 * the block caps; STATS_DDF_E_SINGULAR if a term's Sigma is not positive semi-definite. */
int stats_ddf_kr_alloc(const stats_ddf_model *m, stats_ddf_kr **out) __attribute__((warn_unused_result));
void stats_ddf_kr_free(stats_ddf_kr *k);

/* The adjusted vcov(beta), p x p, owned by the handle. */
const double *stats_ddf_kr_vcov_adj(const stats_ddf_kr *k);
/* t test of l'beta with the adjusted SE and the KR df (pbkrtest Lb_ddf). */
int stats_ddf_kr_contrast(const stats_ddf_kr *k, const double *l, stats_ddf_ttest *out) __attribute__((warn_unused_result));
/* The KR df of l alone, in the callback shape contrast.h takes (ctx: const stats_ddf_kr *). */
int stats_ddf_kr_df(void *ctx, const double *l, double *df) __attribute__((warn_unused_result));
/* KR F test of L beta = 0 (KRmodcomp): scaled F with the adjusted vcov, its df and scaling.
 * L must have full row rank q (STATS_DDF_E_SINGULAR otherwise). */
int stats_ddf_kr_ftest(const stats_ddf_kr *k, const double *L, size_t q, stats_ddf_ftest *out) __attribute__((warn_unused_result));

/* ---- Containment (SAS PROC MIXED DDFM=CONTAIN) --------------------------------------- */
/* A random effect in SAS's sense: some columns of one random term with the variables they
 * are made of.  lme4's (1 + x | g) is two SAS effects, g (column 0) and x*g (column 1);
 * (1 | a/b) gives a and a:b, i.e. {"a"} and {"a", "b"}. */
typedef struct stats_ddf_reffect {
    size_t term;            /* index into stats_ddf_model.terms */
    size_t ncols;
    const size_t *cols;     /* columns of that term belonging to this effect */
    size_t nvars;
    const char *const *vars;
} stats_ddf_reffect;

/* The rule, from SAS's documentation of DDFM=CONTAIN: a random effect contains a fixed
 * term when the random effect's variables include all of the term's variables (syntactic
 * containment: names are compared, data are not; the intercept, with no variables, is
 * contained in every random effect).  The rank contribution of a random effect is the rank
 * it adds to [X Z_1 ... ] taken in order: effects with fewer variables first, ties in the
 * order given (write them in formula order).  A term's df is the smallest rank contribution
 * among the random effects containing it; when none contains it, the residual df
 * n - rank([X Z]).  Hence a between-group factor gets groups - rank(X's between part) only
 * when its grouping is written as containing it (`(1 | sex:subject)`), as in SAS's
 * `random subject(sex)`; with `(1 | subject)` it gets the residual df, as SAS gives.
 * Ranks come from Gram-Schmidt (twice) on unit-norm columns with tolerance 1e-7, R's qr
 * tolerance.  When every effect is on the same grouping factor, Z is block diagonal and
 * rank([X Z]) = rank(Z) + rank((I - P_Z) X) is taken group by group in O(n (p^2 + k^2));
 * otherwise [X Z] is reduced densely and STATS_DDF_E_TOO_LARGE is returned when it has more
 * than STATS_DDF_CONTAIN_MAX_CELLS cells.  Writes nfix df into df_out. */
int stats_ddf_contain(const stats_ddf_model *m, size_t nfix, const stats_ddf_term *fix, size_t neff,
                const stats_ddf_reffect *eff, double *df_out) __attribute__((warn_unused_result));

/* ---- Wald tests with given df (containment, or any fixed df) ------------------------ */
/* t test of l'beta with vcov C (p x p) and the given df (INFINITY for a z test). */
int stats_ddf_wald_contrast(size_t p, const double *beta, const double *vcov, const double *l, double df,
                      stats_ddf_ttest *out) __attribute__((warn_unused_result));
/* F = (L b)'(L C L')^-1 (L b) / q on (q, df); sigma2 scales sum_sq and mean_sq. */
int stats_ddf_wald_ftest(size_t p, const double *beta, const double *vcov, const double *L, size_t q,
                   double df, double sigma2, stats_ddf_ftest *out) __attribute__((warn_unused_result));

/* ---- Type III ANOVA ----------------------------------------------------------------- */
/* lmerTest's contrasts for anova(type = 3) with treatment-coded X (extract_contrasts_type3):
 * with rdX the over-parametrised design (every level of every factor in every term, as
 * lmerTest's get_rdX), L0 = (X^+ rdX)' rounded as R's zapsmall; then, highest-order terms
 * first, the columns of L0 of each term contained in other terms (all its variables in
 * theirs, they have more, and both have the same numeric variables) are replaced by their
 * least-squares residuals on the containing terms' columns; the term's contrast is the
 * transpose of its columns over the rows of rdX that are also columns of X (rd_to_x[j] >= 0
 * names that column), without rows below 1e-8.  Hence in y ~ f * x (factor f, numeric x) the
 * x row tests the slope averaged over f's levels and f's rows test f at x = 0.  With at most
 * one term (or p <= 1) lmerTest uses type 1 instead: the rows of the unit upper-triangular
 * Doolittle factor of X'X, which is what this function returns then.
 * terms: the model's terms except the intercept, in formula order.  L receives, for term t,
 * nrows[t] <= terms[t].ncoef rows of p values starting at row sum_{u<t} terms[u].ncoef
 * (L has sum ncoef rows).  STATS_DDF_E_SINGULAR if X'X is not positive definite. */
int stats_ddf_type3_contrasts(size_t n, size_t p, const double *x, size_t prd, const double *rdx,
                        const long *rd_to_x, size_t nterms, const stats_ddf_term *terms, double *L,
                        size_t *nrows) __attribute__((warn_unused_result));

/* ---- distribution tails used for the p values --------------------------------------- */
/* Two-sided P[|T| > |t|] for Student's t with df (> 0; INFINITY: normal), accurate into the
 * far tail (continued fraction of the incomplete beta in logs).  NaN for bad arguments. */
double stats_ddf_pvalue_t(double t, double df);
/* P[F > f] on (df1, df2) (df2 may be INFINITY), accurate into the far tail.  NaN for bad
 * arguments. */
double stats_ddf_pvalue_f(double f, double df1, double df2);
/* The t quantile with P[T <= x] = prob, 0 < prob < 1, df > 0 (INFINITY: normal).  NaN for
 * bad arguments. */
double stats_ddf_qt(double prob, double df);

#endif
