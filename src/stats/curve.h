/* curve.h - statistics of whole curves over the pitch cycle: one linear mixed model per
 * cycle point, the t curve of a contrast between two levels of a fixed factor, and its
 * family-wise inference by 1-D random field theory and by permutation (MODEL.md section 9;
 * the 1-D formulas are in stats/rft1d.h).
 *
 * At every point the rows of that point are fitted exactly as the statistics stage fits a
 * view holding only them: the formula parsed once, the design built over the point's rows
 * (stats/design.h), REML or ML by stats_lmm_fit_design, the contrast l = grid(level_a) -
 * grid(level_b) of the factor's emmeans reference grid tested with Satterthwaite df
 * (stats/ddf.h), as the pairwise contrast "level_a - level_b" of a fit.  A formula without
 * a random-effects term is fitted by ordinary least squares (R's lm): t with the residual
 * df n - p, residuals y - X beta; with one curve per subject and a two-level factor that is
 * spm1d's two-sample t test.
 *
 * Smoothness: the conditional residuals y - X beta - Z b (after the random effects) of each
 * curve at every point form one residual curve per curve (trial); spm1d's FWHM estimator
 * runs over the curves present at every point.  The RFT threshold uses the smallest
 * Satterthwaite df of the points (the conservative choice when df vary along the cycle),
 * alpha / 2 per tail when two-tailed, with spm1d's Bonferroni replacement for rough fields.
 *
 * Permutation (nperm > 0): the factor's label of each curve is permuted at the level of the
 * blocks (the grouping factor given, e.g. pitcher): when the factor varies within blocks the
 * labels are shuffled among each block's curves (pitch types within a pitcher), when it is
 * constant within every block whole blocks' labels are shuffled among blocks (a
 * between-pitcher factor).  Without blocks (block NULL) every curve is exchangeable.
 * Each permutation refits every point and keeps the curve's
 * maximum statistic (|t| when two-tailed, t otherwise, t = estimate / SE); the observed
 * labelling counts as one of the nperm.  The permutation threshold is the order statistic
 * ceil((1 - alpha) nperm) of those maxima.  The observed curve's clusters above that
 * threshold get the cluster-extent permutation p: the share of the permutations whose
 * widest cluster at the same threshold is at least as wide (Nichols & Holmes 2002).  Each permutation draws from its own splitmix64
 * stream seeded from the seed and its number, so the threshold does not depend on jobs.
 *
 * A leaf module: no I/O, no global state; the frame is borrowed during stats_curve_run (and read
 * by the permutation threads, which share nothing else that they write).
 */
#ifndef PITCHLAB_CURVE_H
#define PITCHLAB_CURVE_H

#include <stddef.h>
#include <stdint.h>

#include "stats/design.h"
#include "stats/lmm.h"

typedef enum stats_curve_status {
    STATS_CURVE_OK = 0,
    STATS_CURVE_E_NOMEM,
    STATS_CURVE_E_ARG,        /* NULL, fewer than 2 points, a point or curve index out of range, alpha */
    STATS_CURVE_E_FORMULA,    /* the formula does not parse */
    STATS_CURVE_E_FACTOR,     /* the contrast's factor is no fixed factor of the model, or a level is missing */
    STATS_CURVE_E_LABELS,     /* a curve changes factor level or block along the cycle */
    STATS_CURVE_E_FIT,        /* the fit at some point failed (msg names the point and the reason) */
    STATS_CURVE_E_SMOOTHNESS, /* no complete residual curve, or a flat one (FWHM undefined) */
    STATS_CURVE_STATUS_COUNT
} stats_curve_status;

const char *stats_curve_strerror(int status);

typedef struct stats_curve_error {
    char msg[320];
} stats_curve_error;

typedef struct stats_curve_input {
    const char *formula;          /* "y ~ pitch_type + (1 | pitcher)" */
    const stats_design_frame *frame;    /* every row of every point */
    size_t npoints;
    const size_t *point;          /* n: the row's point, 0..npoints-1 */
    const double *point_pct;      /* npoints: % of the cycle of each point (cluster limits) */
    size_t ncurves;
    const size_t *curve;          /* n: the row's curve (trial), 0..ncurves-1 */
    const char *factor;           /* the contrast's factor: a column of the frame */
    const char *level_a, *level_b; /* estimate = level_a - level_b */
    double alpha;                 /* family-wise level, e.g. 0.05 */
    int two_tailed;
    size_t nperm;                 /* 0: no permutation threshold */
    uint64_t seed;
    const char *block;            /* permutation blocks: a column of the frame (e.g. pitcher), or NULL */
    size_t jobs;                  /* threads for the permutations (0 or 1: the calling thread) */
    const stats_lmm_options *lmm;       /* NULL: defaults */
} stats_curve_input;

typedef struct stats_curve_point {
    double pct;
    size_t n;                     /* rows fitted */
    double estimate, se, df, t, p;
    int converged, singular;
    double mean_a, sd_a, mean_b, sd_b; /* outcome per level at this point (sd: n - 1) */
    size_t n_a, n_b;
} stats_curve_point;

typedef struct stats_curve_cluster {
    double start_pct, end_pct, extent_pct;
    double extent_resels, height, p;
    int sign;                     /* +1 above the threshold, -1 below minus it */
} stats_curve_cluster;

typedef struct stats_curve_result {
    size_t npoints;
    stats_curve_point *points;
    size_t ncurves_fwhm;          /* complete residual curves used for the FWHM */
    double fwhm;                  /* in points */
    double fwhm_pct;              /* in % of the cycle */
    double df_rft;
    double threshold_rft;
    size_t nperm;                 /* permutations done (observed included), 0 = none */
    double threshold_perm;        /* NaN without permutations */
    size_t nclusters;
    stats_curve_cluster *clusters;      /* above the RFT threshold, RFT cluster p */
    size_t nclusters_perm;
    stats_curve_cluster *clusters_perm; /* above the permutation threshold, permutation p
                                     (extent_resels NaN); none without permutations */
} stats_curve_result;

/* Runs the whole analysis.  On success *out is a new result (stats_curve_result_free); on failure
 * *out is NULL and err (may be NULL) says why.  A point whose optimizer stops before
 * converging is kept with converged = 0. */
int stats_curve_run(const stats_curve_input *in, stats_curve_result **out, stats_curve_error *err) __attribute__((warn_unused_result));

void stats_curve_result_free(stats_curve_result *r);

#endif
