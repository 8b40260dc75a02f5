/* ghjc.h - the glenohumeral joint centre (MODEL.md 2): the functional fit over a
 * range-of-motion or static/model trial, the documented offset fallback, and the
 * expressions of the centre in the shoulder-cluster frame (to place it in every pitching
 * trial of the session) and in the trunk frame (the trial-mean position the dynamics uses,
 * MODEL.md 4).
 *
 * The cluster frame is built from RSAA, RSAC, RSPC: origin RSAC, x = unit(RSAA - RSAC),
 * z = unit((RSAA - RSAC) x (RSPC - RSAC)), y = z x x.  Only its rigidity with the scapula
 * matters: a point fixed in it is fixed in the cluster.  Positions in metres, lab frame, a
 * right arm (mirror left-handed trials first, frames.h).
 *
 * The fit uses GSL; GSL's default error handler aborts, so the program installs its own
 * (STYLE.md).  The functions keep no state between calls. */
#ifndef PITCHLAB_KIN_GHJC_H
#define PITCHLAB_KIN_GHJC_H

#include <stddef.h>

#include "kin/frames.h"

#define KIN_GHJC_WUR __attribute__((warn_unused_result))

/* Status codes of this module; 0 is success.  kin_ghjc_strerror() names each. */
enum kin_ghjc_status {
    KIN_GHJC_OK = 0,
    KIN_GHJC_EARG,     /* NULL pointer, bad option or parameter */
    KIN_GHJC_ENAN,     /* a non-finite input value */
    KIN_GHJC_EGEOM,    /* degenerate cluster (coincident or collinear markers) */
    KIN_GHJC_EFEW,     /* fewer usable frames than opts.min_frames */
    KIN_GHJC_EMOTION,  /* too little motion: the fit is ill-conditioned (rcond < min_rcond) */
    KIN_GHJC_ENOCONV,  /* the least-squares solver did not converge */
    KIN_GHJC_ENOMEM,   /* allocation failed */
    KIN_GHJC_NSTATUS
};

/* Returns a static, never-NULL English message for a status (also for unknown codes). */
const char *kin_ghjc_strerror(int status);

/* Options of the functional fit; every field is stored with the result by the caller. */
typedef struct kin_ghjc_opts {
    kin_frames_tol tol;  /* geometric tolerances of the cluster frame */
    size_t min_frames;   /* fewest usable frames accepted */
    double min_rcond;    /* smallest reciprocal condition number of the Jacobian accepted */
    size_t max_iter;     /* iteration cap of the trust-region solver */
    double xtol, gtol, ftol;  /* GSL convergence tests (gsl_multifit_nlinear_test) */
} kin_ghjc_opts;

/* Defaults: 20 frames; rcond 0.02, which arm swings of about +/-25 deg reach (+/-80 deg
 * give 0.16; rcond falls with the square of the range, and so the accuracy); 200
 * iterations. */
#define KIN_GHJC_OPTS_DEFAULT \
    ((kin_ghjc_opts){KIN_FRAMES_TOL_DEFAULT, 20, 0.02, 200, 1e-12, 1e-12, 1e-12})

/* What the functional fit found and how well. */
typedef struct kin_ghjc_fit {
    double centre[3];  /* the GHJC in the cluster frame, m */
    double radius;     /* its mean distance to the EJC (an upper-arm length), m */
    double rms;        /* root mean square of the distance residuals, m */
    double rcond;      /* reciprocal condition number of the Jacobian at the solution */
    double se;         /* standard error of the centre, sqrt(trace of its covariance), m */
    size_t n_used;     /* frames that entered the fit */
    size_t n_skipped;  /* frames left out for non-finite or degenerate markers */
    size_t n_iter;     /* solver iterations */
} kin_ghjc_fit;

/* Cluster frame of one frame's RSAA, RSAC, RSPC (definition above).  tol may be NULL for
 * the defaults.  ENAN for non-finite input, EGEOM for coincident or collinear markers. */
int kin_ghjc_cluster_frame(const double rsaa[3], const double rsac[3], const double rspc[3],
                           const kin_frames_tol *tol, kin_frames_frame *cluster) KIN_GHJC_WUR;

/* Functional GHJC: over n frames (flat n x 3 arrays, lab), finds the point fixed in the
 * cluster frame minimising the variance of its distance to the EJC, i.e. a sphere fit of the
 * EJC expressed in the cluster frame: an algebraic (linear) sphere fit gives the start and a
 * trust-region least-squares fit (gsl_multifit_nlinear) of |p - e_i| - r refines it.  A start
 * no step can improve (noise-free data: zero residual) is the answer, not a failure.
 * Marker noise tilts each sample's cluster frame, and the tilt, on the 0.3 m lever to the
 * elbow, biases the centre by O(noise^2) (0.3-0.6 mm for 1 mm unfiltered noise on a 6 cm
 * cluster and swings of +/-80 and +/-64 deg, about twice that at +/-50 deg; test_ghjc):
 * fit filtered markers, as the pipeline does.
 * A static/model trial alone usually holds too little motion and gives EMOTION: the caller
 * then uses the offset fallback and records which method it used.
 * Frames with non-finite or degenerate markers are skipped and counted.  opts may be NULL
 * for the defaults.  On EMOTION and ENOCONV *fit still holds the best estimate and the
 * report, so a caller can log why; on other errors *fit is unspecified.  Success does not
 * promise a physiological centre: compare fit->radius with the upper-arm length. */
int kin_ghjc_functional(const double *rsaa, const double *rsac, const double *rspc,
                        const double *ejc, size_t n, const kin_ghjc_opts *opts,
                        kin_ghjc_fit *fit) KIN_GHJC_WUR;

/* Offset fallback: ghjc = RSAC - factor |RSAC - EJC| z_trunk (z_trunk the unit Z_T axis,
 * factor default 0.17, a model parameter).  EARG for a non-positive or non-finite factor or
 * a z_trunk that is not unit within 1e-6, ENAN for non-finite input. */
int kin_ghjc_offset(const double rsac[3], const double ejc[3], const double z_trunk[3],
                    double factor, double ghjc[3]) KIN_GHJC_WUR;

/* The point p given in frame f, in the lab: f.o + f.R p (places a cluster-frame GHJC in a
 * pitching trial, or a trunk-frame GHJC in the trunk).  ENAN for non-finite input. */
int kin_ghjc_place(const kin_frames_frame *f, const double p[3], double out[3]) KIN_GHJC_WUR;

/* Trial-mean GHJC in the trunk frame: the mean of trunk[i].R^T (ghjc_i - trunk[i].o) over the
 * n frames (ghjc flat n x 3, lab) where both are finite.  *n_used (may be NULL) receives the
 * count; EFEW when it is zero. */
int kin_ghjc_trunk_mean(const kin_frames_frame *trunk, const double *ghjc, size_t n,
                        double p_trunk[3], size_t *n_used) KIN_GHJC_WUR;

#endif
