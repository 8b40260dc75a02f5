/* lmmstat.h - summaries of a fitted linear mixed model that lme4 users compute after the fit
 * (MODEL.md section 9): R^2 marginal and conditional, the intra-class correlation of each
 * grouping factor, Wald confidence intervals, and the likelihood-ratio test of two nested
 * models as lme4's anova(m1, m2) gives it.
 *
 * Definitions (the references in tests/test_lmmstat.c use the same ones):
 * - R^2 (Nakagawa & Schielzeth 2013, with Johnson 2014's extension to random slopes):
 *   var_f = variance of the fitted fixed part X beta over the rows (n - 1 denominator);
 *   var_r = sum over random-effects terms of the mean over the rows of z_i' Sigma z_i (for
 *   a random intercept this is its variance); var_e = sigma^2.  Marginal R^2 = var_f /
 *   (var_f + var_r + var_e), conditional R^2 = (var_f + var_r) / (var_f + var_r + var_e).
 * - ICC of a grouping factor: the var_r share of the terms on that factor over
 *   var_r + var_e (the adjusted ICC: fixed effects left out).
 * - Wald intervals: estimate -+ z_(1+level)/2 SE with normal quantiles, as confint(method =
 *   "Wald").
 * - LRT: chisq = deviance_ML(smaller) - deviance_ML(larger), df = difference of the
 *   parameter counts (lme4's npar = fixed effects + covariance parameters + 1), p =
 *   P[chi^2_df > chisq]; both fits must be ML (anova refits REML fits with ML first).
 * A leaf module: nothing here prints, exits or keeps global state.
 */
#ifndef PITCHLAB_LMMSTAT_H
#define PITCHLAB_LMMSTAT_H

#include <stddef.h>

#include "stats/lmm.h"

typedef struct stats_lmmstat_r2 {
    double marginal, conditional;
    double var_fixed, var_random, var_resid;
} stats_lmmstat_r2;

/* R^2 of fit into *out; STATS_LMM_OK, STATS_LMM_E_ARG (NULL), STATS_LMM_E_NOMEM. */
int stats_lmmstat_r2_compute(const stats_lmm_fit *fit, stats_lmmstat_r2 *out) __attribute__((warn_unused_result));

/* ICC of grouping factor g (stats_lmm_groupfactor_name order) into *icc; STATS_LMM_E_ARG when g is out
 * of range. */
int stats_lmmstat_icc(const stats_lmm_fit *fit, size_t g, double *icc) __attribute__((warn_unused_result));

/* Per row i: fixed[i] = x_i' beta, fitted[i] = fixed[i] + sum over terms of z_i' b (the
 * conditional modes at the row's level), lme4's fitted(); each array n values (any may be
 * NULL).  STATS_LMM_E_ARG for a NULL fit. */
int stats_lmmstat_fitted(const stats_lmm_fit *fit, double *fixed, double *fitted) __attribute__((warn_unused_result));

/* Wald interval of an estimate with standard error se at confidence level (0 < level < 1). */
void stats_lmmstat_wald(double estimate, double se, double level, double *lower, double *upper);

/* One profile-likelihood interval. */
typedef struct stats_lmmstat_ci {
    char term[160];   /* "sd_(Intercept)|Subject", "cor_Days.(Intercept)|Subject", "sigma", or
                         a fixed-effect column name (lme4's confint names with oldNames = FALSE) */
    double estimate, lower, upper;
} stats_lmmstat_ci;

/* The number of profile intervals of a fit: its VarCorr rows (variance components as SDs and
 * correlations, then sigma) and its fixed effects, the order of lme4's confint. */
size_t stats_lmmstat_profile_count(const stats_lmm_fit *fit);

/* Profile-likelihood intervals at confidence level (0 < level < 1) as lme4's
 * confint(method = "profile"): for each parameter, the values where the ML deviance
 * minimized over every other parameter rises by qchisq(level, 1) above its minimum.  ml must
 * be an ML fit (lme4 refits a REML fit by ML first).  The variance parameters are profiled
 * on the SD / correlation / sigma scale; a lower limit that the deviance does not reach
 * before an SD of 0 (or a correlation limit before -1 or 1) is reported as 0 (-1, 1), as
 * lme4 does.  out receives stats_lmmstat_profile_count(ml) rows.  The inner minimizations use a
 * Nelder-Mead simplex (GSL) started from the ML estimates, and each limit is found by
 * bracketing and bisection to about 1e-7 of the parameter's scale.  STATS_LMM_E_ARG (a REML fit,
 * level outside (0, 1)), STATS_LMM_E_NOMEM, STATS_LMM_E_NO_CONVERGENCE (a limit could not be
 * bracketed). */
int stats_lmmstat_profile_ci(const stats_lmm_fit *ml, double level, stats_lmmstat_ci *out) __attribute__((warn_unused_result));

/* Residual diagnostics for the report's figures.
 * Binned residuals: the n (fitted, residual) pairs sorted by fitted value and cut into nbins
 * bins of (nearly) equal count; per bin the mean fitted value, the mean residual and the SD
 * of the residuals (n - 1 denominator; 0 for a bin of one).  nbins is lowered to n when
 * larger; *nout receives the bins written.
 * Normal QQ: the residuals standardized by their SD (n - 1), sorted, at npts probability
 * points p_i = (i - a) / (m + 1 - 2a) of R's ppoints (a = 3/8 for m <= 10, else 1/2), m =
 * min(npts, n): theo[i] = qnorm(p_i), samp[i] = the sample quantile of type 7 at p_i (the
 * sorted standardized residuals themselves when m = n).  *nout receives m.
 * Both return STATS_LMM_OK, STATS_LMM_E_ARG (n < 2, NULL, a non-finite value), STATS_LMM_E_NOMEM. */
int stats_lmmstat_binned_residuals(const double *fitted, const double *resid, size_t n, size_t nbins, double *bx,
                             double *by, double *bsd, size_t *nout) __attribute__((warn_unused_result));
int stats_lmmstat_qq(const double *resid, size_t n, size_t npts, double *theo, double *samp, size_t *nout)
    __attribute__((warn_unused_result));

/* Likelihood-ratio test of nested ML fits: dev0/npar0 of the smaller model, dev1/npar1 of
 * the larger.  Writes chisq (clamped at 0, as anova prints it), df = npar1 - npar0 and p.
 * STATS_LMM_E_ARG when npar1 <= npar0. */
int stats_lmmstat_lrt(double dev0, size_t npar0, double dev1, size_t npar1, double *chisq, double *df, double *p)
    __attribute__((warn_unused_result));

#endif
