/* lm.h - the linear model of a formula without random-effects terms, as R's lm() fits it
 * (MODEL.md section 9): weighted least squares on the design's X and y.
 *
 * With prior weights w (all 1 when none are given): beta = (X'WX)^-1 X'Wy, residual
 * variance sigma^2 = sum w r^2 / (n_w - p) with n_w the rows of positive weight, vcov =
 * sigma^2 (X'WX)^-1, t tests on n_w - p df.  logLik is R's logLik.lm: 0.5 (sum log w -
 * n_w (log(2 pi) + 1 - log n_w + log sum w r^2)) on p + 1 parameters, AIC and BIC from it
 * (BIC with log n_w).  R^2 is summary.lm's: 1 - sum w r^2 / sum w (y - ybar_w)^2 with the
 * weighted mean (0 instead of ybar_w without an intercept), and the adjusted R^2.
 * The normal equations are solved by a Cholesky factorization of X'WX, which the design has
 * already checked to be of full rank.  A leaf: nothing here prints, exits or keeps global
 * state; the fit borrows the design, which must outlive it.
 */
#ifndef PITCHLAB_LM_H
#define PITCHLAB_LM_H

#include <stddef.h>

#include "stats/design.h"

typedef enum stats_lm_status {
    STATS_LM_OK = 0,
    STATS_LM_E_NOMEM,
    STATS_LM_E_ARG,      /* NULL design or output */
    STATS_LM_E_WEIGHT,   /* a weight negative or not finite (stats_lm_error.msg names the row) */
    STATS_LM_E_DF,       /* no residual df: n_w <= p */
    STATS_LM_E_NUMERIC,  /* X'WX not positive definite */
    STATS_LM_STATUS_COUNT
} stats_lm_status;

typedef struct stats_lm_error {
    char msg[160];
} stats_lm_error;

typedef struct stats_lm_fit stats_lm_fit;

/* Fits y ~ X of design d with weights w (n values, NULL for none; copied).  On success *out
 * is a new fit (stats_lm_free); on failure *out is NULL and err (may be NULL) says why. */
int stats_lm_fit_design(const stats_design *d, const double *w, stats_lm_fit **out, stats_lm_error *err) __attribute__((warn_unused_result));

void stats_lm_free(stats_lm_fit *fit);

/* Static message for an stats_lm_status; never NULL. */
const char *stats_lm_strerror(int status);

/* Accessors: pointers belong to the fit. */
const stats_design *stats_lm_design(const stats_lm_fit *fit);
size_t stats_lm_n(const stats_lm_fit *fit);         /* rows with positive weight */
size_t stats_lm_p(const stats_lm_fit *fit);
const double *stats_lm_beta(const stats_lm_fit *fit);
const double *stats_lm_vcov(const stats_lm_fit *fit); /* p x p */
double stats_lm_se(const stats_lm_fit *fit, size_t j);
double stats_lm_sigma(const stats_lm_fit *fit);
double stats_lm_df_resid(const stats_lm_fit *fit);  /* n_w - p */
double stats_lm_loglik(const stats_lm_fit *fit);
size_t stats_lm_npar(const stats_lm_fit *fit);      /* p + 1 */
double stats_lm_aic(const stats_lm_fit *fit);
double stats_lm_bic(const stats_lm_fit *fit);
double stats_lm_r2(const stats_lm_fit *fit);
double stats_lm_r2_adjusted(const stats_lm_fit *fit);
const double *stats_lm_fitted(const stats_lm_fit *fit);    /* all n rows of the design */
const double *stats_lm_residuals(const stats_lm_fit *fit); /* y - fitted, unweighted */

#endif
