/* fit.h - the statistics stage: linear mixed models (and, for a formula without a random
 * term, linear models) fitted to the rows of a SQL view or table, with their inference,
 * stored in the fit tables (MODEL.md section 9; schema/004_stats.sql, 012_fit_summaries.sql).
 * Besides the fit: R^2 and ICC, BLUPs, optional intervals (Wald, profile), emmeans at chosen
 * covariate values, trends, pairwise adjustments, the within/between decomposition, stored
 * residuals, and the likelihood-ratio test of two stored fits (fit_lrt_run).
 *
 * A fit reads the columns its formula names from the view (names checked against the
 * schema, then quoted), drops rows with NULL in any of them, builds the model matrices
 * (stats/design.h), fits REML or ML (stats/lmm.h), computes Satterthwaite df and, when asked,
 * Kenward-Roger or containment df, Type III F tests, and for every categorical main effect
 * the emmeans and pairwise contrasts (unadjusted and Tukey; stats/ddf.h, stats/ptukey.h).
 * Every result table is written in one transaction: on any error nothing is written.
 * Type III hypotheses are lmerTest's for treatment contrasts: a term's coefficients plus the
 * coefficients of each higher-order term that adds only factors to it, averaged over those
 * factors' levels (so a covariate in an interaction with a factor is tested at its average
 * slope, a factor in an interaction with a covariate at covariate = 0).
 *
 * Under containment, whose df belong to model terms (SAS), the emmeans and pairwise
 * contrasts of a factor take that factor's df, as SAS's LSMEANS does; Type III rows are the
 * Wald F of lmerTest's hypothesis with the term's df.
 *
 * Text columns and factor(x) are categorical.  Level order is sort order (bytes for text,
 * numeric for numbers) unless a fit_level_order puts given levels first (R's relevel for
 * one level, factor(levels = ...) for all of them).
 *
 * The result is a plain struct the caller owns (fit_result_free); its strings and arrays
 * live as long as it does and do not refer to the database. */
#ifndef PITCHLAB_FIT_H
#define PITCHLAB_FIT_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "base/sbuf.h"
#include "stats/contrast.h"
#include "stats/lmm.h"

typedef enum fit_ddf_method {
    FIT_DDF_SATTERTHWAITE = 0,  /* lmerTest's default */
    FIT_DDF_KENWARD_ROGER,      /* pbkrtest; REML fits only */
    FIT_DDF_CONTAINMENT,        /* SAS PROC MIXED DDFM=CONTAIN */
    FIT_DDF_COUNT
} fit_ddf_method;

/* The name the tables and the command line use: "satterthwaite", "kenward-roger",
 * "containment"; NULL for values out of range. */
const char *fit_ddf_name(fit_ddf_method m);
/* The method named s (as fit_ddf_name writes it) into *m; 0 on success, -1 when unknown. */
int fit_ddf_parse(const char *s, fit_ddf_method *m) __attribute__((warn_unused_result));

/* Level order of one categorical column: the listed levels come first in the order given,
 * every other level of the data follows in sort order.  Every listed level must occur in
 * the rows used. */
typedef struct fit_level_order {
    const char *column;          /* column name (factor(x) may be written for x) */
    const char *const *levels;
    size_t nlevels;
} fit_level_order;

/* Confidence intervals `fit --confint` adds: none, Wald (normal quantiles, fixed effects),
 * profile likelihood (variance components as SDs and correlations, sigma and the fixed
 * effects, on the ML deviance: a REML fit is refitted by ML for them, as lme4 does). */
typedef enum fit_ci_method { FIT_CI_NONE = 0, FIT_CI_WALD, FIT_CI_PROFILE } fit_ci_method;

typedef struct fit_options {
    int reml;                        /* 1 REML (default), 0 ML */
    fit_ddf_method ddf;              /* extra df method besides Satterthwaite */
    const char *label;               /* stored in fit.label; NULL for none */
    const fit_level_order *orders;   /* norders entries, borrowed during the call */
    size_t norders;
    const stats_lmm_options *lmm;          /* optimizer settings; NULL = stats_lmm_options_default */
    fit_ci_method confint;           /* intervals to add (FIT_CI_NONE) */
    double conf_level;               /* their level (0.95) */
    /* Within/between decomposition (fit --decompose X --group G): the formula gets the
     * terms within(X, G) + between(X, G) and the result the test that their slopes are
     * equal.  NULL for none. */
    const char *decompose, *decompose_group;
    stats_contrast_adjust adjust;          /* pairwise adjustment besides Tukey (STATS_CONTRAST_ADJUST_TUKEY) */
    const char *weights;             /* column of prior weights (lm and lmer weights = ); NULL none */
    const stats_design_at *at;             /* emmeans at these covariate values (fit --at x=V), nat */
    size_t nat;
    const char *trend;               /* emtrends of this covariate (fit --trend x); NULL none */
    int store_obs;                   /* 1: keep and store each row's fitted value and residual */
    int defer_store;                 /* 1: compute only, nothing written (r->id 0); fit_result_store
                                        writes the result later, e.g. several in a fixed order */
} fit_options;

/* Fills o with the defaults: REML, Satterthwaite, no label, sort-order levels. */
void fit_options_default(fit_options *o);

/* ---- the result ---- */
typedef struct fit_coef {
    char *term;
    double estimate, std_error, df, t_value, p_value;
} fit_coef;

typedef struct fit_ftest {
    char *term;
    double sum_sq, mean_sq, num_df, den_df, f_value, p_value;
} fit_ftest;

typedef struct fit_emmean {
    char *level;
    double emmean, std_error, df, lower_cl, upper_cl, t_value, p_value;
} fit_emmean;

typedef struct fit_contrast {
    char *contrast;              /* "A - B": level A minus level B, A before B in level order */
    double estimate, std_error, df, t_value, p_value, lower_cl, upper_cl;
    double p_tukey, lower_cl_tukey, upper_cl_tukey;
    double p_adjusted, lower_cl_adjusted, upper_cl_adjusted; /* fit_pairwise.adjust */
} fit_contrast;

/* emmeans and pairwise contrasts of one categorical main effect. */
typedef struct fit_pairwise {
    char *factor;                /* R's label of the factor: "Type", "factor(x)" */
    stats_contrast_adjust adjust;      /* the adjustment of the *_adjusted fields (fit_options.adjust) */
    size_t nlevels;
    fit_emmean *emmeans;         /* nlevels */
    size_t ncontrasts;           /* nlevels (nlevels - 1) / 2 */
    fit_contrast *contrasts;
} fit_pairwise;

/* Everything that depends on the df method. */
typedef struct fit_inference {
    fit_ddf_method method;
    fit_coef *coef;              /* p coefficients, model.matrix order */
    fit_ftest *anova;            /* nanova rows (fit_result.nanova) */
    fit_pairwise *pairwise;      /* npairwise (fit_result.npairwise) */
} fit_inference;

typedef struct fit_varcomp {
    char *grp, *var1, *var2;     /* var1/var2 NULL where lme4 has NA */
    double vcov, sdcor;
} fit_varcomp;

typedef struct fit_group {
    char *factor;
    size_t nlevels;
} fit_group;

/* `compare` only: descriptive statistics of the outcome per level of the compared factor. */
typedef struct fit_level_stat {
    char *level;
    size_t n_groups, n_obs;
    double mean, sd;             /* sd: NaN with one row */
} fit_level_stat;

/* One confidence interval: a fixed effect's by its column name, or (profile) a variance
 * component's as lme4 names it: "sd_(Intercept)|pitcher", "cor_x.(Intercept)|pitcher", "sigma". */
typedef struct fit_ci {
    char *term;
    double lower, upper, level;
    const char *method;          /* static: "wald" or "profile" */
} fit_ci;

/* One emtrends row: the slope of the outcome on fit_options.trend at a level of a factor
 * (factor NULL, level "overall", when the model has no categorical main effect). */
typedef struct fit_trend {
    char *factor, *level;
    double trend, se, df, lower, upper, t, p;
} fit_trend;

/* ICC of one grouping factor (stats/lmmstat.h). */
typedef struct fit_icc {
    char *group;
    double icc;
} fit_icc;

/* One conditional mode (BLUP) with its conditional SD. */
typedef struct fit_ranef_row {
    char *grp, *term, *level;    /* grouping factor, coefficient, level of the factor */
    double condval, condsd;
} fit_ranef_row;

typedef struct fit_result {
    long long id;                /* fit.id of the stored rows */
    char *kind;                  /* "fit" or "compare" */
    char *view, *formula, *label, *options_json;
    char data_hash[33];
    char created_at[32];
    int reml;
    fit_ddf_method ddf;
    stats_contrast_adjust adjust;
    size_t n_used, n_dropped, p;
    double sigma, loglik, criterion, aic, bic; /* criterion: REMLcrit (REML) or deviance (ML) */
    size_t loglik_df;
    int converged, singular;
    size_t iterations, evaluations;
    double max_grad;
    char *optimizer_message;
    size_t nvarcomp;
    fit_varcomp *varcomp;
    size_t ngroups;
    fit_group *groups;
    size_t nanova, npairwise;
    size_t ninference;           /* 1 (Satterthwaite), or 2 with the asked method second */
    fit_inference inference[2];
    const char *model;           /* static: "lmm", or "lm" for a formula without random terms */
    char *weights;               /* the weights column, or NULL */
    double r2_marginal, r2_conditional; /* Nakagawa & Schielzeth (stats/lmmstat.h); lm: R^2 */
    size_t nranef;
    fit_ranef_row *ranef;
    char *trend_var;             /* fit_options.trend, or NULL */
    size_t ntrends;
    fit_trend *trends;        /* every term x coefficient x level, lme4's ranef() order */
    size_t nobs;                 /* fit_options.store_obs: n_used, else 0 */
    double *obs_y, *obs_fitted, *obs_fixed; /* per row used, in read order */
    size_t nicc;
    fit_icc *icc;                /* one per grouping factor (groups[] order) */
    size_t nconfint;
    fit_ci *confint;             /* fit_options.confint: Wald, one per fixed effect; profile,
                                    the variance components, sigma, then the fixed effects */
    int has_equal_slopes;        /* fit_options.decompose: within minus between slope, */
    fit_coef equal_slopes;       /* Satterthwaite t test (term "within - between") */
    double conf_level;           /* level of confint[] and of the slope intervals */
    size_t slope_coef[2];        /* decompose: columns of the within and the between slope */
    double slope_lower[2], slope_upper[2]; /* their t intervals at conf_level (Satterthwaite df) */
    char *compare_factor;        /* compare: the factor; else NULL */
    size_t nlevel_stats;
    fit_level_stat *level_stats;
} fit_result;

/* Frees a result and everything in it; accepts NULL. */
void fit_result_free(fit_result *r);

/* Fits formula_text to the rows of view (or table) `view` and stores the result.  On success
 * *out is the new result (fit_result_free).  Errors, with nothing written and *out NULL:
 * PL_ENOTFOUND (no such view or column), PL_EUSAGE (a formula that does not parse, with its
 * 1-based position; a level order naming a column that is not categorical or a level that
 * does not occur; Kenward-Roger asked of an ML fit; --at / --trend naming no plain numeric
 * term), PL_EUNSUPPORTED (a construct outside the supported subset, a model too large for the
 * asked df method, Kenward-Roger df with weights, profile intervals of a linear model), PL_EDATA (no rows, a
 * constant or non-numeric outcome, a rank-deficient design, a grouping factor with one level,
 * a numerically singular system), PL_EDB, PL_ENOMEM.  A fit whose optimizer stopped before
 * converging is stored and returned with converged = 0. */
int fit_run(sqlite3 *db, const char *view, const char *formula_text, const fit_options *o, fit_result **out,
            pl_err *err) __attribute__((warn_unused_result));

/* The dissertation's Tables 21-22: outcome ~ by + (1 | group) fitted and stored like
 * fit_run (kind 'compare'), plus per level of `by` the number of groups, rows, mean and SD of
 * the outcome (fit_level_summary).  Same errors as fit_run. */
int fit_compare(sqlite3 *db, const char *view, const char *outcome, const char *by, const char *group,
                const fit_options *o, fit_result **out, pl_err *err) __attribute__((warn_unused_result));

/* Writes a result computed with fit_options.defer_store into the fit tables in one
 * transaction (as fit_run would have) and sets r->id; on error nothing is written and r->id
 * stays 0.  PL_EUSAGE for a result already stored. */
int fit_result_store(sqlite3 *db, fit_result *r, pl_err *err) __attribute__((warn_unused_result));

/* One model of a likelihood-ratio test, refitted by ML. */
typedef struct fit_lrt_model {
    char *name;                  /* as given: the fit's label or id */
    long long fit_id;
    char *view, *formula, *weights;
    const char *model;           /* static: "lmm" or "lm" */
    size_t nobs, npar;           /* npar: lme4's, fixed effects + covariance parameters + 1 */
    double deviance, loglik, aic, bic;
} fit_lrt_model;

/* lme4's anova(m1, m2): models[0] has fewer parameters; chisq = its ML deviance minus the
 * other's, on df = the difference in parameters. */
typedef struct fit_lrt {
    fit_lrt_model models[2];
    double chisq, df, p;
} fit_lrt;

void fit_lrt_free(fit_lrt *t);

/* Looks up two stored fits by name (label, or id), refits each by ML on its view as stored
 * now (as anova refits REML fits), and tests the smaller against the larger.  Nothing is
 * written.  Errors: PL_ENOTFOUND (no such fit), PL_EUSAGE (the same number of parameters),
 * PL_EDATA (different numbers of rows: not nested models of one data set), and those of
 * fit_run.  On success *out is the result (fit_lrt_free). */
int fit_lrt_run(sqlite3 *db, const char *name1, const char *name2, fit_lrt **out, pl_err *err)
    __attribute__((warn_unused_result));

/* Appends t as {"chisq", "df", "p", "models": [{"name", "fit_id", "view", "formula", "nobs",
 * "model", "npar", "deviance", "loglik", "aic", "bic"}]}. */
void fit_lrt_json(const fit_lrt *t, sbuf *b);

/* Appends r as one JSON object in the layout and key names of the model records of
 * the .ref.json files of ../shared/data/stats (fixef[], varcorr.table[], sigma, REMLcrit or
 * deviance_ML, logLik, AIC, BIC, nobs, ngroups, singular, anova_type3_<method>, pairwise[]),
 * plus fit_id, view, n_dropped, convergence and, for compare, level_summary[].  Non-finite
 * numbers are written as null.  Check sbuf_failed(b) afterwards. */
void fit_result_json(const fit_result *r, sbuf *b);

#endif
