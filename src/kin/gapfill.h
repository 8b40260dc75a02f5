/* gapfill.h - filling short gaps in sampled marker signals by cubic spline.
 *
 * Implements MODEL.md section 6 ("Gaps up to max_gap frames are filled by cubic spline;
 * longer gaps leave the dependent outputs NULL for those frames").
 *
 * A gap is a maximal run of invalid frames (mask 0 or a non-finite coordinate).
 *   - An interior gap of at most max_gap frames is filled by a natural cubic spline
 *     (GSL gsl_interp_cspline) through the support points: the up to KIN_GAPFILL_SUPPORT
 *     nearest valid frames on each side of the gap, taken only from the unbroken valid run
 *     that touches the gap, and only from frames valid on input (frames filled earlier in
 *     the same call never support another gap).  At least KIN_GAPFILL_MIN_SUPPORT frames are
 *     needed on each side; with fewer the gap is left invalid and counted as unsupported.
 *   - A gap touching the first or the last frame is never filled, whatever its length:
 *     filling it would be extrapolation.  It is left invalid and counted as an edge gap.
 *   - A gap longer than max_gap is left invalid.  max_gap = 0 fills nothing.
 * Every frame left invalid is NaN on return and 0 in the mask; filled frames are 1 in the
 * mask.  Each left gap is counted once in gaps_left (and, when it applies, also in
 * edge_gaps or unsupported_gaps).
 */
#ifndef PITCHLAB_KIN_GAPFILL_H
#define PITCHLAB_KIN_GAPFILL_H
#include <stddef.h>

#define KIN_GAPFILL_SUPPORT 4     /* valid frames used on each side of a gap, at most */
#define KIN_GAPFILL_MIN_SUPPORT 2 /* valid frames needed on each side of a gap */

typedef enum {
    KIN_GAPFILL_OK = 0,
    KIN_GAPFILL_EINVAL, /* NULL signal or n = 0 */
    KIN_GAPFILL_ENOMEM, /* allocation failed or the size would overflow */
    KIN_GAPFILL_EGSL,   /* GSL's interpolation reported an error */
    KIN_GAPFILL_ECOUNT  /* number of codes; not an error */
} kin_gapfill_status;

typedef struct {
    size_t gaps_filled;      /* gaps filled by the spline */
    size_t frames_filled;    /* frames in those gaps */
    size_t gaps_left;        /* gaps left invalid, for whatever reason */
    size_t frames_left;      /* frames in those gaps */
    size_t edge_gaps;        /* of gaps_left: those touching the first or last frame */
    size_t unsupported_gaps; /* of gaps_left: short enough, but too few valid neighbours */
} kin_gapfill_stats;

/* Message for a status code; never NULL. */
const char *kin_gapfill_strerror(int status);

/* Fills the gaps of x[0..n-1] in place by the rule above.  valid may be NULL (validity is
 * then finiteness alone); when given it is updated.  stats may be NULL.  On failure the
 * signal may be partly filled and stats are not written. */
int kin_gapfill_fill(double *x, unsigned char *valid, size_t n, size_t max_gap,
                 kin_gapfill_stats *stats) __attribute__((warn_unused_result));

/* The same for n frames of xyz triplets (flat row-major) with one validity per frame: a
 * frame is valid when its mask is set and all three coordinates are finite; each
 * coordinate is filled through the same support frames. */
int kin_gapfill_fill_xyz(double *xyz, unsigned char *valid, size_t n, size_t max_gap,
                     kin_gapfill_stats *stats) __attribute__((warn_unused_result));

#endif
