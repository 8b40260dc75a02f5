/* cardan.h - Cardan decompositions of segment orientations with the clinical signs of
 * MODEL.md section 3, their forward functions, time unwrapping of angle series and segment
 * angular velocity vectors from rotation-matrix series.
 *
 * Conventions shared with the frames and dynamics modules:
 * - A rotation matrix is a flat row-major double[9]; its columns are the segment's axes
 *   expressed in the parent (usually lab) frame, so R[3*r + c] is component r of axis c.
 * - Sequences are intrinsic: R_child = R_parent Ra(q1) Rb(q2) Rc(q3), Ra(q) the right-hand
 *   elementary rotation about axis a.
 * - Clinical angles (radians) for a right arm:
 *     trunk  R_T = H Ry(tilt) Rx(-lean) Rz(rot)   (H = heading frame of the throw direction)
 *     GH     R_H = R_T Rx(-abd) Ry(hz) Rz(ax)     (ax: internal rotation +)
 *     elbow  R_F = R_H Ry(-flex)                   (hinge)
 *     wrist  R_W = R_F Ry(-wflex) Rx(dev) Rz(pron)
 *
 * Every function is pure (no state, no allocation, no printing). */
#ifndef PITCHLAB_KIN_CARDAN_H
#define PITCHLAB_KIN_CARDAN_H

#include <stddef.h>

#define KIN_CARDAN_WUR __attribute__((warn_unused_result))

/* Status codes of this module; 0 is success.  kin_cardan_strerror() names each. */
enum kin_cardan_status {
    KIN_CARDAN_OK = 0,
    KIN_CARDAN_EARG,      /* NULL pointer, unknown sequence, bad step or size */
    KIN_CARDAN_ENAN,      /* a non-finite input value */
    KIN_CARDAN_ENOTROT,   /* a matrix that is not a proper rotation within tolerance */
    KIN_CARDAN_EGIMBAL,   /* middle angle within the lock tolerance of +/-90 deg */
    KIN_CARDAN_EHEADING,  /* throw direction zero or vertical: no heading */
    KIN_CARDAN_ESHORT,    /* series too short for the requested derivative */
    KIN_CARDAN_NSTATUS
};

/* Returns a static, never-NULL English message for a status (also for unknown codes). */
const char *kin_cardan_strerror(int status);

/* The two Tait-Bryan sequences MODEL.md uses. */
enum kin_cardan_seq {
    KIN_CARDAN_XYZ = 0,  /* R = Rx(q1) Ry(q2) Rz(q3) */
    KIN_CARDAN_YXZ = 1   /* R = Ry(q1) Rx(q2) Rz(q3) */
};

/* Default lock tolerance: the cosine of the middle angle below which the first and last
 * axes are treated as aligned (about 0.057 deg from +/-90 deg). */
#define KIN_CARDAN_LOCK_COS_DEFAULT 1e-3

/* Default tolerance of the rotation check: max |R^T R - I| entry and |det R - 1|. */
#define KIN_CARDAN_ROT_TOL_DEFAULT 1e-6

/* Writes the rotation of sequence seq with angles q (radians) into R.
 * Returns KIN_CARDAN_EARG for NULL pointers or an unknown sequence, ENAN for non-finite q. */
int kin_cardan_compose(int seq, const double q[3], double R[9]) KIN_CARDAN_WUR;

/* Decomposes the rotation R into the angles q of sequence seq: q1 and q3 in (-pi, pi],
 * q2 in [-pi/2, pi/2].  R must be a rotation (checked to KIN_CARDAN_ROT_TOL_DEFAULT:
 * ENOTROT otherwise).  When |cos q2| < lock_cos the status is KIN_CARDAN_EGIMBAL and q still
 * holds one valid decomposition, with q3 = 0 and q1 carrying the combined rotation; callers
 * that accept locked frames may use it, nothing else promises continuity there. */
int kin_cardan_decompose(int seq, const double R[9], double lock_cos, double q[3])
    KIN_CARDAN_WUR;

/* Heading frame H of a throw direction d (lab): columns x = horizontal part of d made unit,
 * z = lab Z, y = z x x.  EHEADING when d has (almost) no horizontal part. */
int kin_cardan_heading(const double throw_dir[3], double H[9]) KIN_CARDAN_WUR;

/* Trunk angles in the lab: ang = {tilt, lean, rotation} with R_T = H Ry(tilt) Rx(-lean)
 * Rz(rot), H the heading frame of throw_dir.  Rotation is zero when the chest (X_T) faces the
 * throw direction; tilt + forward, lean + toward the glove side (+Y of H for a right arm).
 * Statuses as kin_cardan_decompose, plus EHEADING. */
int kin_cardan_trunk(const double R_T[9], const double throw_dir[3], double lock_cos,
                     double ang[3]) KIN_CARDAN_WUR;

/* Forward trunk function: R_T from {tilt, lean, rotation} and the throw direction. */
int kin_cardan_trunk_matrix(const double ang[3], const double throw_dir[3], double R_T[9])
    KIN_CARDAN_WUR;

/* Glenohumeral angles of the humerus in the trunk: ang = {abduction, horizontal abduction,
 * axial rotation} with R_H = R_T Rx(-abd) Ry(hz) Rz(ax); external rotation is negative.
 * Both matrices lab-frame rotations.  Statuses as kin_cardan_decompose. */
int kin_cardan_gh(const double R_T[9], const double R_H[9], double lock_cos, double ang[3])
    KIN_CARDAN_WUR;

/* Forward GH function: R_H = R_T Rx(-abd) Ry(hz) Rz(ax). */
int kin_cardan_gh_matrix(const double R_T[9], const double ang[3], double R_H[9])
    KIN_CARDAN_WUR;

/* Elbow flexion from the hinge geometry: with u = the forearm's long axis z_f expressed in
 * the humerus frame, flex = atan2(-u_x, u_z) is the angle of the forearm in the humerus's
 * x-z (hinge) plane, 0 straight, + toward anterior, in (-pi, pi].  *out_of_plane (may be
 * NULL) receives asin(u_y), the forearm's departure from that plane (the carrying-angle
 * part that a one-degree-of-freedom hinge does not represent; 0 for a pure hinge).
 * Statuses: EARG, ENAN, ENOTROT, and EGIMBAL when the forearm lies within
 * KIN_CARDAN_LOCK_COS_DEFAULT (as a sine) of the hinge axis, where flex is meaningless
 * (both outputs are still written). */
int kin_cardan_elbow(const double R_H[9], const double R_F[9], double *flex,
                     double *out_of_plane) KIN_CARDAN_WUR;

/* Forward elbow function: R_F = R_H Ry(-flex). */
int kin_cardan_elbow_matrix(const double R_H[9], double flex, double R_F[9]) KIN_CARDAN_WUR;

/* Wrist angles of the hand in the forearm: ang = {flexion, ulnar deviation, pronation} with
 * R_W = R_F Ry(-wflex) Rx(dev) Rz(pron).  Statuses as kin_cardan_decompose. */
int kin_cardan_wrist(const double R_F[9], const double R_W[9], double lock_cos, double ang[3])
    KIN_CARDAN_WUR;

/* Forward wrist function: R_W = R_F Ry(-wflex) Rx(dev) Rz(pron). */
int kin_cardan_wrist_matrix(const double R_F[9], const double ang[3], double R_W[9])
    KIN_CARDAN_WUR;

/* Unwraps an angle series in place so that consecutive finite samples differ by at most pi
 * (adds multiples of 2 pi).  NaN samples stay NaN and the next finite sample is unwrapped
 * against the last finite one, which assumes the angle moved less than pi across the gap.
 * Returns EARG when a is NULL and n > 0. */
int kin_cardan_unwrap(double *a, size_t n) KIN_CARDAN_WUR;

/* Angular velocity vectors of a segment from its orientation series R (n x 9, row-major
 * rotations, sample step h seconds).  With Rdot from central differences (second-order
 * one-sided differences at the ends and beside non-finite frames), W = R^T Rdot is made
 * skew-symmetric and omega_body = (W32, W13, W21): the angular velocity in the segment's
 * own axes, the frame the dynamics' w^T I w uses; omega_lab = R omega_body is the same
 * vector in the parent (lab) axes.  Either output (n x 3) may be NULL.  A frame whose
 * stencil lacks finite rotations gets NaN; *n_nan (may be NULL) counts them.  The error is
 * O(h^2): per component at most (h^2 / 6) max |R'''| (Frobenius) for central frames.
 * Input rotations are not re-checked for orthonormality.
 * Returns EARG (NULL R, h <= 0 or non-finite), ESHORT (n < 3). */
int kin_cardan_omega(const double *R, size_t n, double h, double *omega_body,
                     double *omega_lab, size_t *n_nan) KIN_CARDAN_WUR;

#endif
