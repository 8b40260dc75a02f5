/* infer.h - the inference of a fitted model (MODEL.md section 9): t tests of the fixed
 * effects, lmerTest's Type III F tests, emmeans with pairwise contrasts, emtrends and
 * single contrasts, each with the df of one method (Satterthwaite, Kenward-Roger,
 * containment) or, for a linear model, on the residual df.
 *
 * A leaf module over the other stats leaves: it takes a mixed model (lmm.h) or a linear
 * model (lm.h) with the formula it was fitted from (formula.h), builds what the df methods
 * need (ddf.h) once, and answers each question with plain rows (stats_ddf_ttest, stats_ddf_ftest,
 * stats_contrast_set).  It keeps borrowed pointers to the fit and the formula: both must outlive
 * the handle.  Nothing here prints, exits or keeps global state.  Errors return a status and
 * fill an stats_infer_error with a one-line message. */
#ifndef PITCHLAB_INFER_H
#define PITCHLAB_INFER_H

#include <stddef.h>

#include "contrast.h"
#include "ddf.h"
#include "design.h"
#include "formula.h"
#include "lm.h"
#include "lmm.h"

typedef enum stats_infer_method {
    STATS_INFER_SATTERTHWAITE = 0, /* lmerTest's default; every mixed-model handle has it */
    STATS_INFER_KENWARD_ROGER,     /* pbkrtest; REML fits, asked for at stats_infer_alloc_lmm */
    STATS_INFER_CONTAINMENT,       /* SAS PROC MIXED DDFM=CONTAIN, asked for at stats_infer_alloc_lmm */
    STATS_INFER_METHOD_COUNT
} stats_infer_method;

typedef enum stats_infer_status {
    STATS_INFER_OK = 0,
    STATS_INFER_E_NOMEM,
    STATS_INFER_E_DATA,        /* a statistic cannot be computed for these data (message says why) */
    STATS_INFER_E_UNSUPPORTED, /* a size cap or a model this module cannot map (message says which) */
    STATS_INFER_E_USAGE,       /* a reference-grid value (stats_design_at) names no plain numeric variable */
    STATS_INFER_E_NOTFOUND     /* a named column is not in the design */
} stats_infer_status;

typedef struct stats_infer_error {
    char msg[512]; /* one line, naming the statistic and what went wrong */
} stats_infer_error;

typedef struct stats_infer stats_infer;

/* A mixed model's inference: Satterthwaite always, plus Kenward-Roger or containment when
 * extra names it (STATS_INFER_SATTERTHWAITE: nothing more).  On success *out is a new handle owned
 * by the caller (stats_infer_free). */
int stats_infer_alloc_lmm(const stats_lmm_fit *fit, const stats_formula *f, stats_infer_method extra, stats_infer **out, stats_infer_error *err)
    __attribute__((warn_unused_result));
/* A linear model's inference: every t and F test on the residual df, whatever the method. */
int stats_infer_alloc_lm(const stats_lm_fit *lm, const stats_formula *f, stats_infer **out, stats_infer_error *err)
    __attribute__((warn_unused_result));
void stats_infer_free(stats_infer *ic);

/* The fixed-effect terms (the design's, without the intercept): how many, and the label of
 * term t (design order). */
size_t stats_infer_nterms(const stats_infer *ic);
const char *stats_infer_term_label(const stats_infer *ic, size_t t);

/* The categorical main effects (one-variable factor terms with at least two levels) in
 * design order, the factors emmeans are computed for: up to stats_infer_nterms labels into out,
 * their number into *n.  The labels are the design's. */
void stats_infer_factors(const stats_infer *ic, const char **out, size_t *n);

/* t test of coefficient j (design column) by method (containment: the df of the term the
 * column belongs to). */
int stats_infer_coef(const stats_infer *ic, stats_infer_method method, size_t j, stats_ddf_ttest *out, stats_infer_error *err)
    __attribute__((warn_unused_result));

/* t test of the contrast l'beta (l: p values) with Satterthwaite df (a linear model: the
 * residual df).  what names the contrast in an error message. */
int stats_infer_contrast(const stats_infer *ic, const double *l, const char *what, stats_ddf_ttest *out, stats_infer_error *err)
    __attribute__((warn_unused_result));

/* lmerTest's Type III F test of term t (design order) by method.  The hypothesis, with
 * treatment contrasts: one row per coefficient of the term plus, for every higher-order term
 * that adds only factors to it, that term's coefficients averaged over the added factors'
 * levels (the reference level contributes zero).  So a covariate in an interaction with a
 * factor is tested at its slope averaged over the factor (cake: temp in recipe * temp),
 * while a factor in an interaction with a covariate is tested at covariate = 0, as lmerTest
 * does. */
int stats_infer_anova(const stats_infer *ic, stats_infer_method method, size_t t, stats_ddf_ftest *out, stats_infer_error *err)
    __attribute__((warn_unused_result));

/* emmeans and pairwise contrasts of one factor over the design's reference grid (numeric
 * variables at their means, or at the values of at[0..nat-1]), by stats/contrast with the
 * df of each contrast by method (Kenward-Roger also with its adjusted vcov) and intervals at
 * conf_level.  On success *out is a new set owned by the caller (stats_contrast_set_free). */
int stats_infer_emmeans(const stats_infer *ic, stats_infer_method method, const char *factor, const stats_design_at *at, size_t nat,
                  double conf_level, stats_contrast_adjust adjust, stats_contrast_set **out, stats_infer_error *err)
    __attribute__((warn_unused_result));

/* One emtrends row: the slope of a variable at one level. */
typedef struct stats_infer_trend_row {
    double estimate, se, df, t, p, lower, upper;
} stats_infer_trend_row;

/* emtrends: the change of the reference-grid prediction per unit of var at each level of
 * factor (factor NULL: one row averaged over every factor), the other numeric variables at
 * their means or at at[] (an entry for var itself is ignored).  The model is linear in a
 * plain variable, so the difference of the grid rows at var = 1 and var = 0 is the exact
 * derivative; t tests and intervals (at conf_level) as stats_infer_contrast.  rows: one per level
 * of factor (1 when factor is NULL); *nrows receives their number. */
int stats_infer_trend(const stats_infer *ic, const char *var, const char *factor, const stats_design_at *at, size_t nat,
                double conf_level, stats_infer_trend_row *rows, size_t maxrows, size_t *nrows, stats_infer_error *err)
    __attribute__((warn_unused_result));

#endif
