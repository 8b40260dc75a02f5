/* lmm.h - linear mixed-model fitter: REML and ML by the profiled deviance over the relative
 * covariance factor theta (MODEL.md section 9; Bates, Maechler, Bolker, Walker 2015,
 * "Fitting linear mixed-effects models using lme4", JSS 67(1), sections 3.3-3.6).
 *
 * Model y = X beta + Z b + e, b = Lambda(theta) u, u ~ N(0, sigma^2 I), e ~ N(0, sigma^2 I).
 * Each random-effects term has a k x k lower-triangular factor T filled column by column
 * from theta (lme4's order of terms and of theta), Sigma_term = sigma^2 T T'.
 *
 * The penalized least-squares system is factored blockwise: the grouping factor with the
 * most levels comes first and its part of Lambda'Z'Z Lambda + I is block diagonal (one
 * K x K block per level, K = columns of all its terms); the other factors' columns are
 * reached by a Schur complement stored in an envelope (profile) matrix, which is block
 * diagonal for a factor that nests the first one and dense for a crossed one; the fixed
 * effects and the outcome are a final (p+1) x (p+1) Schur complement.  All cross-products
 * are formed once, so an evaluation costs O(levels K^3 + envelope work), independent of
 * the number of rows.  Crossed designs whose second factor has many levels (thousands)
 * make the envelope dense and slow; nested and single-factor designs scale linearly.
 *
 * The criterion is minimized over theta with bounds (diagonal elements >= 0) by a
 * modified Newton method on central finite differences (absolute eigenvalues, escape from
 * saddles, steps kept inside the bounds and halved until the criterion decreases).  At
 * convergence, diagonal elements below singular_tol are put exactly on the bound when that
 * does not raise the criterion, and a fit left with a zero variance is restarted once from
 * that variance at 1 (the criterion is not convex; the lower optimum is kept).  Boundary
 * fits are flagged singular by lme4's isSingular rule.
 *
 * Thread-compatibility: a fit may be used from one thread at a time; distinct fits share
 * nothing.  Functions taking a const fit write only the fit's own preallocated workspace.
 */
#ifndef PITCHLAB_LMM_H
#define PITCHLAB_LMM_H

#include <stddef.h>

#include "stats/design.h"
#include "stats/formula.h"

/* A random-effects term may have at most this many columns (k). */
#define STATS_LMM_MAX_TERM_COLUMNS 64

typedef enum stats_lmm_status {
    STATS_LMM_OK = 0,
    STATS_LMM_E_NOMEM,
    STATS_LMM_E_ARG,              /* NULL or out-of-range argument, sigma <= 0 */
    STATS_LMM_E_PARSE,            /* the formula does not parse (stats_lmm_error.pos, .msg) */
    STATS_LMM_E_UNSUPPORTED,      /* the formula uses a construct outside the supported subset */
    STATS_LMM_E_EMPTY,            /* no data rows */
    STATS_LMM_E_NO_COLUMN,        /* the formula names a column the data lack */
    STATS_LMM_E_OUTCOME_TEXT,     /* non-numeric outcome */
    STATS_LMM_E_CONSTANT_OUTCOME, /* constant outcome */
    STATS_LMM_E_RANK,             /* rank-deficient fixed-effects design (columns in .msg) */
    STATS_LMM_E_ONE_LEVEL,        /* a grouping factor (or fixed factor) with one level */
    STATS_LMM_E_DATA,             /* other data problem: non-finite value, unknown level, text in
                               I(), as many random effects as rows */
    STATS_LMM_E_NO_RANEF,         /* no random-effects term: not a mixed model */
    STATS_LMM_E_NUMERIC,          /* a factorization failed (numerically singular system) */
    STATS_LMM_E_NO_CONVERGENCE,   /* optimizer stopped before convergence (see stats_lmm_fit_design) */
    STATS_LMM_STATUS_COUNT
} stats_lmm_status;

/* Details of a failure: pos is the 1-based formula position for STATS_LMM_E_PARSE (else 0). */
typedef struct stats_lmm_error {
    size_t pos;
    char msg[256];
} stats_lmm_error;

/* Estimation options; the values used are stored in the fit (stats_lmm_options_used). */
typedef struct stats_lmm_options {
    int reml;            /* 1: REML (default), 0: ML */
    double xtol;         /* converged when a full Newton step moves theta by at most
                            xtol * (1 + max|theta|) (default 1e-10) */
    double gtol;         /* ... or the projected gradient is at most gtol (default 1e-9) */
    size_t max_iter;     /* Newton iterations (default 500) */
    size_t max_eval;     /* criterion evaluations (default 100000) */
    double fd_step;      /* relative finite-difference step for the gradient (default 1e-4;
                            the Hessian uses 10 times it) */
    double singular_tol; /* isSingular: a diagonal theta below this is singular (1e-4) */
} stats_lmm_options;

/* Fills o with the defaults above. */
void stats_lmm_options_default(stats_lmm_options *o);

/* Convergence report of a fit. */
typedef struct stats_lmm_convergence {
    int converged;        /* 1 when a stopping test was met */
    size_t iterations;    /* Newton iterations */
    size_t evaluations;   /* criterion evaluations, finite differences included */
    double max_grad;      /* max |projected gradient| at the optimum */
    const char *message;  /* static text: which test stopped the optimizer */
} stats_lmm_convergence;

/* Deviance components at some theta, lme4's devcomp$cmp names. */
typedef struct stats_lmm_devcomp {
    double ldL2;      /* log det(L)^2, L L' = Lambda'Z'Z Lambda + I */
    double ldRX2;     /* log det(RX)^2 */
    double wrss;      /* |y - X beta - Z b|^2 at the PLS solution (computed over the rows) */
    double ussq;      /* |u|^2 */
    double pwrss;     /* wrss + ussq (from the factorization) */
    double crit;      /* profiled deviance (REML criterion or ML deviance per the fit) */
    double sigma_ml;  /* sqrt(pwrss / n) */
    double sigma_reml; /* sqrt(pwrss / (n - p)) */
} stats_lmm_devcomp;

/* One row of VarCorr as a data frame (lme4 as.data.frame(VarCorr(), order = "lower.tri")). */
typedef struct stats_lmm_varcorr_row {
    const char *grp;   /* term name ("Subject", "Subject.1") or "Residual" */
    const char *var1;  /* column name; NULL for the residual */
    const char *var2;  /* second column for a covariance row, else NULL */
    double vcov;       /* variance or covariance */
    double sdcor;      /* standard deviation or correlation */
} stats_lmm_varcorr_row;

typedef struct stats_lmm_fit stats_lmm_fit;

/* Fits the model described by design d (which the fit borrows: d must outlive the fit).
 * opt NULL means defaults.  On success *out is a new fit (stats_lmm_free).  STATS_LMM_E_NO_CONVERGENCE
 * is the one error that still sets *out, to the fit at the last iterate, for reporting;
 * on every other error *out is NULL.  err (may be NULL) receives details. */
__attribute__((warn_unused_result))
int stats_lmm_fit_design(const stats_design *d, const stats_lmm_options *opt, stats_lmm_fit **out, stats_lmm_error *err);

/* stats_lmm_fit_design with prior weights w (n values, each positive and finite; NULL for none;
 * copied): the residual variance of row i is sigma^2 / w[i], as lmer(weights = w).  The
 * penalized least squares run on the rows of X, y and Z times sqrt(w), and the criterion
 * (REML or ML deviance, -2 log-likelihood) includes -sum(log w), as lme4's does. */
__attribute__((warn_unused_result))
int stats_lmm_fit_design_weighted(const stats_design *d, const double *w, const stats_lmm_options *opt, stats_lmm_fit **out,
                            stats_lmm_error *err);

/* Parses formula_text, builds the design over fr and fits it; the fit owns the formula and
 * the design (fr may be freed on return).  Same contract for *out as stats_lmm_fit_design. */
__attribute__((warn_unused_result))
int stats_lmm_fit_formula(const char *formula_text, const stats_design_frame *fr, const stats_lmm_options *opt,
                    stats_lmm_fit **out, stats_lmm_error *err);

/* Frees a fit; accepts NULL. */
void stats_lmm_free(stats_lmm_fit *fit);

/* Static English message for an stats_lmm_status; never NULL. */
const char *stats_lmm_strerror(int status);

/* ---- accessors ----
 * They take a fit returned by stats_lmm_fit_design / stats_lmm_fit_formula (never NULL) and do not
 * fail: an index out of range gives NULL, 0 or NaN.  Returned pointers belong to the fit
 * and stay valid until stats_lmm_free. */

/* ---- data and design ---- */
const stats_design *stats_lmm_design(const stats_lmm_fit *fit);
size_t stats_lmm_n(const stats_lmm_fit *fit);
size_t stats_lmm_p(const stats_lmm_fit *fit);
const double *stats_lmm_X(const stats_lmm_fit *fit);          /* n x p row-major */
const double *stats_lmm_y(const stats_lmm_fit *fit);          /* n */
const char *stats_lmm_fixef_name(const stats_lmm_fit *fit, size_t j);
int stats_lmm_reml(const stats_lmm_fit *fit);
const stats_lmm_options *stats_lmm_options_used(const stats_lmm_fit *fit);
const double *stats_lmm_weights(const stats_lmm_fit *fit);    /* the prior weights (n), or NULL */

/* ---- estimates ---- */
const double *stats_lmm_beta(const stats_lmm_fit *fit);       /* p */
const double *stats_lmm_vcov(const stats_lmm_fit *fit);       /* p x p: sigma^2 (X'V^-1 X)^-1, unadjusted */
double stats_lmm_se(const stats_lmm_fit *fit, size_t j);      /* sqrt of vcov diagonal */
size_t stats_lmm_ntheta(const stats_lmm_fit *fit);
const double *stats_lmm_theta(const stats_lmm_fit *fit);
const char *stats_lmm_theta_name(const stats_lmm_fit *fit, size_t i); /* "Subject.Days.(Intercept)" */
double stats_lmm_theta_lower(const stats_lmm_fit *fit, size_t i);     /* 0 or -HUGE_VAL */
double stats_lmm_sigma(const stats_lmm_fit *fit);
double stats_lmm_sigma2(const stats_lmm_fit *fit);
/* REML criterion (REML fits) or ML deviance (ML fits), both -2 log-likelihood. */
double stats_lmm_criterion(const stats_lmm_fit *fit);
double stats_lmm_loglik(const stats_lmm_fit *fit);
size_t stats_lmm_loglik_df(const stats_lmm_fit *fit);         /* p + ntheta + 1 */
double stats_lmm_aic(const stats_lmm_fit *fit);
double stats_lmm_bic(const stats_lmm_fit *fit);
int stats_lmm_singular(const stats_lmm_fit *fit);
const stats_lmm_convergence *stats_lmm_convergence_info(const stats_lmm_fit *fit);
/* Variance components: rows in VarCorr order, residual last. */
size_t stats_lmm_nvarcorr(const stats_lmm_fit *fit);
int stats_lmm_varcorr(const stats_lmm_fit *fit, size_t i, stats_lmm_varcorr_row *row);
/* Grouping factors (distinct), in order of first use by the terms, with level counts. */
size_t stats_lmm_ngroupfactors(const stats_lmm_fit *fit);
const char *stats_lmm_groupfactor_name(const stats_lmm_fit *fit, size_t i);
size_t stats_lmm_groupfactor_nlevels(const stats_lmm_fit *fit, size_t i);

/* ---- random-effects terms (lme4 order) ---- */
size_t stats_lmm_nre(const stats_lmm_fit *fit);
const char *stats_lmm_re_group(const stats_lmm_fit *fit, size_t r);   /* grouping factor */
const char *stats_lmm_re_name(const stats_lmm_fit *fit, size_t r);    /* VarCorr term name */
size_t stats_lmm_re_nlevels(const stats_lmm_fit *fit, size_t r);
const char *stats_lmm_re_level(const stats_lmm_fit *fit, size_t r, size_t l);
const size_t *stats_lmm_re_index(const stats_lmm_fit *fit, size_t r); /* n level indices */
size_t stats_lmm_re_k(const stats_lmm_fit *fit, size_t r);
const double *stats_lmm_re_Z(const stats_lmm_fit *fit, size_t r);     /* n x k row-major */
const char *stats_lmm_re_colname(const stats_lmm_fit *fit, size_t r, size_t j);
const double *stats_lmm_re_sigma(const stats_lmm_fit *fit, size_t r); /* fitted Sigma, k x k, data units */
/* Conditional mode of coefficient j of term r at level l, and its conditional SD (lme4
 * ranef(condVar = TRUE)). */
int stats_lmm_ranef(const stats_lmm_fit *fit, size_t r, size_t l, size_t j, double *condval, double *condsd);

/* ---- evaluation at other parameters (the inference helpers call these many times) ---- */

/* Profiled criterion and its components at theta (ntheta values), with the fit's REML flag. */
__attribute__((warn_unused_result))
int stats_lmm_devcomp_at(const stats_lmm_fit *fit, const double *theta, stats_lmm_devcomp *out);

/* Deviance as lmerTest's devfun_vp: varpar = (theta[0..ntheta-1], sigma). Not profiled over sigma:
   dev_ML(theta, sigma) = ldL2(theta) + (wrss + ussq)(theta) / sigma^2 + n log(2 pi sigma^2)
   REML: dev_ML + 2 log|det RX(theta)| - p log(2 pi sigma^2)   (RX: Cholesky factor of the Schur complement
   X'X - ... i.e. RX'RX = X'V^-1X * sigma^2 in lme4's scaling). Uses the fit's REML flag.
   Returns STATS_LMM_E_ARG for sigma <= 0. */
__attribute__((warn_unused_result))
int stats_lmm_devfun_varpar(const stats_lmm_fit *fit, const double *varpar, double *dev);
/* vcov(beta) at varpar: sigma^2 (RX'RX)^-1 with RX at theta, p x p row-major, into caller's array. */
__attribute__((warn_unused_result))
int stats_lmm_vcov_varpar(const stats_lmm_fit *fit, const double *varpar, double *vcov);
/* The ML deviance at theta with beta_j held at b, minimized over the other coefficients and
 * sigma (whatever the fit's REML flag): ldL2 + n (1 + log(2 pi (pwrss + (b - beta_j)^2 /
 * c_jj) / n)), beta and c = (RX'RX)^-1 at theta.  For profile intervals of fixed effects. */
__attribute__((warn_unused_result))
int stats_lmm_profile_fixed_at(const stats_lmm_fit *fit, const double *theta, size_t j, double b, double *dev);
size_t stats_lmm_nvarpar(const stats_lmm_fit *fit);              /* ntheta + 1 */
__attribute__((warn_unused_result))
int stats_lmm_varpar(const stats_lmm_fit *fit, double *varpar);  /* the fitted (theta, sigma) */

#endif
