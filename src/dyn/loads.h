/* loads.h - the joint loads and joint powers of the arm as the field reports them
 * (MODEL.md 4b), from one frame's Newton-Euler pass (newton.h).
 *
 * At the shoulder (GHJC: trunk on humerus), elbow (EJC: upper arm on forearm) and wrist (WJC:
 * forearm on hand) the load is the force and moment the proximal segment exerts on the
 * whole distal chain, moment about the joint centre: F = sum m (a_G - g), M = sum [(p_G - c)
 * x m (a_G - g) + I alpha + w x I w] over the distal bodies, ball included while it has
 * mass.  newton.c's inward pass already holds exactly these sums (dyn_newton_result.force and
 * .moment of the joint's distal body); this module resolves them in the distal segment's axes
 * (H, F, W) and in the proximal one's (T, H, F), with the signs of MODEL.md 4b:
 *   shoulder, in H: F.x_h anterior, F.y_h medial, F.z_h compressive (+ proximal, resists
 *     distraction); M.z_h + internal rotation;
 *   elbow, in F: F.z_f compressive; M.x_f + varus (resists the valgus load of late
 *     cocking); M.y_f flexion;
 *   wrist, in W: the same six components.
 * Powers (Robertson & Winter 1980), frame-independent scalars in W: the joint force power
 * F . v_c (v_c the joint centre's velocity), the joint moment power M . (w_distal -
 * w_proximal) (positive: the joint's moment generates energy, negative: it absorbs), and the
 * moment's proximal term M . w_proximal.  The proximal segment loses F . v_c + M . w_proximal
 * across the joint (the transfer), the distal chain gains F . v_c + M . w_distal = transfer +
 * joint moment power, and that is the rate of change of the distal chain's kinetic and
 * potential energy.
 *
 * Leaf module: plain arrays, no allocation, no state. */
#ifndef PITCHLAB_DYN_LOADS_H
#define PITCHLAB_DYN_LOADS_H

#include <stddef.h>

#include "dyn/model.h"
#include "dyn/newton.h"

enum { DYN_LOADS_SHOULDER, DYN_LOADS_ELBOW, DYN_LOADS_WRIST, DYN_LOADS_NJOINT };

/* Per joint, 12 components in this order: force x, y, z and moment x, y, z in the distal
 * frame, then force x, y, z and moment x, y, z in the proximal frame (N, N m). */
#define DYN_LOADS_NCOMP 12
#define DYN_LOADS_NVAL (DYN_LOADS_NJOINT * DYN_LOADS_NCOMP)
/* Per frame power values (W): the joint force power F . v_c of shoulder, elbow, wrist, then
 * the joint moment power M . (w_distal - w_proximal) of the same three, then M . w_proximal
 * of the same three. */
#define DYN_LOADS_NPOWER (3 * DYN_LOADS_NJOINT)

typedef enum {
    DYN_LOADS_OK = 0,
    DYN_LOADS_EINVAL,  /* NULL pointer, a model that is not dyn_model_arm_build's arm, bad range */
    DYN_LOADS_NSTATUS
} dyn_loads_status;

/* Message for a status code; never NULL. */
const char *dyn_loads_strerror(int status);

/* Resolves one frame's loads and powers of the arm m (built by dyn_model_arm_build) from
 * dyn_newton_inverse's result nr of that frame: val[j * 12 + k] as above, power[9].
 * Returns DYN_LOADS_EINVAL for NULL pointers or a model with other bodies than the arm's. */
__attribute__((warn_unused_result))
int dyn_loads_arm(const dyn_model *m, const dyn_newton_result *nr, double val[DYN_LOADS_NVAL],
                  double power[DYN_LOADS_NPOWER]);

/* The arm slot of one frame (degrees): the elevation of the forearm (elbow to wrist) above
 * the horizontal, in the plane normal to the throw (the arm's lab x axis, the heading
 * frame): atan2(d.z, -d.y) with d = -z_f, so 90 is straight overhand, 0 a level sidearm
 * (wrist lateral of the elbow), negative below.  The right-arm view holds for either hand. */
__attribute__((warn_unused_result))
int dyn_loads_arm_slot(const dyn_newton_result *nr, double *deg);

/* The pitch-cycle percentage of frame f given the four event frames (FC, MER, BR, MIR,
 * increasing, FC < MIR) and their stored percentages: piecewise linear through the four,
 * which is the linear normalisation when the percentages are the linear ones and the
 * landmark registration otherwise; outside FC..MIR it extends the end pieces. */
double dyn_loads_frame_pct(double f, const size_t ev_frame[4], const double ev_pct[4]);

/* Peak of series x (n frames, stride values apart: x[i * stride]) over frames from..to
 * inclusive, ignoring NaN: the largest value and its first frame, the smallest and its
 * first frame.  *max_at = *min_at = (size_t)-1 and the values NaN when every sample is NaN.
 * DYN_LOADS_EINVAL for NULL pointers, stride 0, from > to or to >= n. */
__attribute__((warn_unused_result))
int dyn_loads_peak(const double *x, size_t n, size_t stride, size_t from, size_t to,
                   double *max, size_t *max_at, double *min, size_t *min_at);

/* Integrals of a power series p (n frames, stride apart, W; plus p2 sample by sample when p2
 * is not NULL) over frames from..to at sample interval h (s), exact for the piecewise-linear
 * interpolant of the samples: *net = the integral (J), *pos = that of its positive part,
 * *neg = that of its negative part as a positive number (net = pos - neg; each linear piece
 * that changes sign is split at its zero).  A NaN sample drops the pieces touching it and
 * counts in *skipped (pieces).  DYN_LOADS_EINVAL for NULL pointers (but p2), stride 0,
 * h <= 0, from > to or to >= n. */
__attribute__((warn_unused_result))
int dyn_loads_energy(const double *p, const double *p2, size_t n, size_t stride, size_t from, size_t to,
                     double h, double *net, double *pos, double *neg, size_t *skipped);

/* The OBP energies of the shoulder and elbow (and wrist) from a power array (n frames x
 * DYN_LOADS_NPOWER, dyn_loads_arm's layout) over frames from..to: out[j][1] generation and
 * out[j][2] absorption = the integrals of the positive and negative parts of the joint
 * moment power; out[j][0] transfer = the energy that passed through the joint neither
 * generated nor absorbed there: the integral of F . v_c + M . w_proximal (what the proximal
 * segment gave up across the joint) less the absorption.  So the proximal segment gave up
 * transfer + absorption and the distal chain received transfer + generation.  (This is how
 * OBP's published numbers relate: thorax_distal_transfer_fp_br - shoulder_transfer_fp_br =
 * shoulder_absorption_fp_br in its poi_metrics.csv.)  *skipped sums the pieces left out for
 * NaN.  Errors as dyn_loads_energy. */
__attribute__((warn_unused_result))
int dyn_loads_arm_energy(const double *power, size_t n, size_t from, size_t to, double h,
                         double out[DYN_LOADS_NJOINT][3], size_t *skipped);

#endif
