/* contrast.h - estimated marginal means and pairwise comparisons of the levels of a factor,
 * as emmeans 1.8 gives them for a mixed model (MODEL.md section 9: pitch-type comparisons,
 * the dissertation's Tables 21-22).
 *
 * Input is a reference grid: one row l_i of X per level (nlevels x p, built by the design
 * module: numeric covariates at their means, other factors averaged), beta, the covariance
 * of beta to use (unadjusted for Satterthwaite, the Kenward-Roger adjusted one for KR) and a
 * df callback (stats_ddf_satt_df / stats_ddf_kr_df, or a fixed df).  Each level gets emmean l_i'beta,
 * its SE, df, confidence interval, t and two-sided p; each pair i < j (emmeans' order:
 * "A - B" is the first level minus the second) gets the contrast (l_i - l_j)'beta with its
 * own df, unadjusted p and CI, and the Tukey-adjusted ones: p = P[Q > |t| sqrt 2] for the
 * studentized range of nlevels means with that df, CI estimate +- q_(level) / sqrt 2 SE,
 * and the rows of a chosen adjustment (stats_contrast_adjust).
 * A leaf module: nothing here prints, exits or keeps global state.
 */
#ifndef PITCHLAB_CONTRAST_H
#define PITCHLAB_CONTRAST_H

#include <stddef.h>

typedef enum stats_contrast_status {
    STATS_CONTRAST_OK = 0,
    STATS_CONTRAST_E_ARG,      /* NULL, fewer than 2 levels, level outside (0, 1), non-finite input */
    STATS_CONTRAST_E_NOMEM,
    STATS_CONTRAST_E_DF,       /* the df callback failed or gave df <= 0 / NaN */
    STATS_CONTRAST_E_SINGULAR, /* an emmean or contrast has variance <= 0 */
    STATS_CONTRAST_E_TUKEY,    /* the studentized range computation failed */
    STATS_CONTRAST_STATUS_COUNT
} stats_contrast_status;

/* Message for a status code; never NULL ("unknown status" for codes out of range). */
const char *stats_contrast_strerror(int status);

/* df of the linear combination l'beta (l: p values); 0 on success.  The ctx is the caller's
 * (e.g. a const stats_ddf_satt * for stats_ddf_satt_df). */
typedef int (*stats_contrast_df_fn)(void *ctx, const double *l, double *df);

/* Multiplicity adjustment of the pairwise p values and intervals, as emmeans' `adjust`
 * with m = nlevels (nlevels - 1) / 2 contrasts: Tukey (studentized range of nlevels means),
 * Bonferroni (p m, limits at t_(1 - alpha / 2m)), Holm (step-down p values; limits are
 * Bonferroni's, as emmeans gives them), Sidak (1 - (1 - p)^m, limits at t_(1 - (1 -
 * (1 - alpha)^(1/m)) / 2)), none.  Adjusted p values are capped at 1. */
typedef enum stats_contrast_adjust {
    STATS_CONTRAST_ADJUST_TUKEY = 0,
    STATS_CONTRAST_ADJUST_BONFERRONI,
    STATS_CONTRAST_ADJUST_HOLM,
    STATS_CONTRAST_ADJUST_SIDAK,
    STATS_CONTRAST_ADJUST_NONE,
    STATS_CONTRAST_ADJUST_COUNT
} stats_contrast_adjust;

/* emmeans' name of an adjustment ("tukey", "bonferroni", "holm", "sidak", "none"); NULL out
 * of range. */
const char *stats_contrast_adjust_name(stats_contrast_adjust a);
/* The adjustment named s into *a; 0, or -1 for an unknown name. */
int stats_contrast_adjust_parse(const char *s, stats_contrast_adjust *a) __attribute__((warn_unused_result));

typedef struct stats_contrast_input {
    size_t nlevels, p;
    const double *grid;         /* nlevels x p: reference-grid rows, one per level */
    const char *const *levels;  /* nlevels names, used in the "A - B" labels */
    const double *beta;         /* p */
    const double *vcov;         /* p x p */
    stats_contrast_df_fn df;
    void *df_ctx;
    double conf_level;          /* e.g. 0.95 */
    stats_contrast_adjust adjust;     /* for stats_contrast_pair_adjusted (0: Tukey) */
} stats_contrast_input;

/* One estimate: an emmean, or a pairwise contrast (unadjusted or Tukey). */
typedef struct stats_contrast_row {
    const char *label;          /* level name or "A - B"; owned by the result set */
    double estimate, se, df, lower, upper, t, p;
} stats_contrast_row;

typedef struct stats_contrast_set stats_contrast_set;

/* Computes every emmean and every pairwise contrast.  On success *out is a new set owned by
 * the caller (stats_contrast_set_free); on failure *out is NULL.  Success does not promise
 * finite Tukey results when df is infinite (the normal limit is used then). */
int stats_contrast_compute(const stats_contrast_input *in, stats_contrast_set **out) __attribute__((warn_unused_result));
void stats_contrast_set_free(stats_contrast_set *s);

size_t stats_contrast_nlevels(const stats_contrast_set *s);
/* nlevels (nlevels - 1) / 2 */
size_t stats_contrast_npairs(const stats_contrast_set *s);
/* Rows owned by the set, NULL for an index out of range. */
const stats_contrast_row *stats_contrast_emmean(const stats_contrast_set *s, size_t i);
const stats_contrast_row *stats_contrast_pair(const stats_contrast_set *s, size_t k);
const stats_contrast_row *stats_contrast_pair_tukey(const stats_contrast_set *s, size_t k);

/* The pairwise rows with the input's adjustment (the Tukey rows for STATS_CONTRAST_ADJUST_TUKEY,
 * the unadjusted ones for STATS_CONTRAST_ADJUST_NONE). */
const stats_contrast_row *stats_contrast_pair_adjusted(const stats_contrast_set *s, size_t k);

/* A df callback for a fixed df (containment, residual): ctx points to the double. */
int stats_contrast_fixed_df(void *ctx, const double *l, double *df) __attribute__((warn_unused_result));

#endif
