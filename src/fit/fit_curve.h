/* fit_curve.h - the curve-statistics stage: a view of one row per trial x cycle point ->
 * one mixed model per point, the t curve of a contrast and its family-wise thresholds
 * (stats/curve.h, stats/rft1d.h) -> the curve tables (schema/014_curve.sql).
 *
 * The view must have trial_id (one curve per trial) and pct (the point's % of the cycle),
 * plus the columns the formula names.  Rows with NULL in any of those are dropped (and
 * counted), as `pitchlab fit` drops them, so the fit at a point is the fit `pitchlab fit`
 * makes of a view holding that point's rows.  A column with any text is categorical as a
 * whole; level order is sort order.
 *
 * The contrast "A - B" names two levels of one fixed factor of the formula (the first
 * categorical main effect having both, unless factor is given).  Permutation blocks are
 * the grouping column of the formula's first random-effects term (e.g. pitcher); a formula
 * without one is fitted by least squares at each point (stats/curve.h) and its curves are
 * permuted freely. */
#ifndef PITCHLAB_FIT_CURVE_H
#define PITCHLAB_FIT_CURVE_H
#include <sqlite3.h>
#include <stddef.h>
#include <stdint.h>

#include "base/err.h"
#include "base/sbuf.h"
#include "stats/curve.h"

typedef struct fit_curve_options {
    const char *label;      /* stored in curve.label; NULL for none */
    const char *factor;     /* the contrast's factor; NULL: found from the levels */
    double alpha;           /* default 0.05 */
    int two_tailed;         /* default 1 */
    int reml;               /* default 1 */
    size_t nperm;           /* default 0: no permutation threshold */
    uint64_t seed;          /* default 1 */
    int jobs;               /* permutation threads; 0 (default): one per online core */
} fit_curve_options;

void fit_curve_options_default(fit_curve_options *o);

typedef struct fit_curve_result {
    long long id;
    char *view, *outcome, *formula, *factor, *level_a, *level_b, *contrast, *label, *block;
    size_t n_rows, n_dropped, n_curves;
    double alpha;
    int two_tailed, reml;
    uint64_t seed;
    char created_at[32];
    stats_curve_result *res;
} fit_curve_result;

void fit_curve_result_free(fit_curve_result *r);

/* Runs the analysis of `outcome` with the right-hand side `rhs` ("~ pitch_type + (1 |
 * pitcher)") and the contrast "A - B" over view and stores it.  On success *out is the new
 * result.  Errors, with nothing written and *out NULL: PL_ENOTFOUND (no such view or
 * column), PL_EUSAGE (a formula or contrast that does not parse, a level not in the data),
 * PL_EUNSUPPORTED (a construct outside the formula subset, --perm with an interaction as
 * the first grouping), PL_EDATA (no rows, a fit that fails at some point, undefined
 * smoothness), PL_EDB, PL_ENOMEM. */
int fit_curve_run(sqlite3 *db, const char *view, const char *outcome, const char *rhs, const char *contrast,
                  const fit_curve_options *o, fit_curve_result **out, pl_err *err) __attribute__((warn_unused_result));

/* Appends r as one JSON object: curve_id, view, formula, contrast, points[] (pct, estimate,
 * se, df, t, p, n, mean_a, sd_a, mean_b, sd_b), fwhm, fwhm_pct, df_rft, threshold_rft,
 * two_tailed, alpha, threshold_perm (null without permutations), n_perm, clusters[] (RFT:
 * start_pct, end_pct, extent_pct, sign, p) and clusters_perm[] (the same above the
 * permutation threshold, with permutation p).  Check sbuf_failed(b) afterwards. */
void fit_curve_result_json(const fit_curve_result *r, sbuf *b);

#endif
