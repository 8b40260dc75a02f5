/* lower.h - the lower body of a pitch as Driveline's OpenBiomechanics (OBP) reports it:
 * the pelvis frame and its angles, stride length and angle, the ground reaction force of a
 * C3D force plate in the lab, and the peaks of that force (sql/poi_lower_body.sql documents
 * the columns built from these).  A leaf: plain arrays in, numbers out.
 *
 * Pelvis P (the markers of MODEL.md 2's Appendix B set, LASI RASI LPSI RPSI):
 *   origin = midpoint of the ASIS markers; y_p = unit(LASI - RASI) (left);
 *   x_p = the part of mid-ASIS - mid-PSIS normal to y_p, made unit (anterior);
 *   z_p = x_p x y_p (superior).
 * With the pelvis in the anatomical position P coincides with the trunk frame T, so its
 * angles use the trunk's sequence and signs (MODEL.md 3, kin_cardan_trunk): tilt +
 * anterior, lean + when the throwing-side hip is above the glove-side one (OBP's "hip
 * hike"), rotation + toward the throw and zero when the pelvis faces the throw.
 *
 * Force plates (C3D FORCE_PLATFORM:TYPE), channels in the order the plate lists them,
 * already scaled to N (and N m) by the importer:
 *   type 1: Fx Fy Fz Px Py Tz         -> F = (Fx, Fy, Fz)
 *   type 2: Fx Fy Fz Mx My Mz         -> F = (Fx, Fy, Fz)
 *   type 3: Fx12 Fx34 Fy14 Fy23 Fz1 Fz2 Fz3 Fz4 -> F = (Fx12 + Fx34, Fy14 + Fy23, Fz1 + .. + Fz4)
 *   type 4: as type 2, uncalibrated: F = rows 0..2 of CAL_MATRIX times the channel vector.
 *           CAL_MATRIX is stored row-major (output row x input column) and C3D pads every
 *           plate's matrix to the largest channel count of the file, so its row length is
 *           kin_lower_cal_columns() and only its first n_chan columns are used.
 * F is in the plate's axes, which the CORNERS give (corner 1 in the plate's +x +y quadrant,
 * 2 in -x +y, 3 in -x -y, 4 in +x -y): x = unit(c1 + c4 - c2 - c3), y = the part of
 * c1 + c2 - c3 - c4 normal to x, made unit, z = x y.  The lab force is R F with R = [x y z].
 * Plates and exporters differ in whether they store the force on the plate or on the foot;
 * the ground reaction force on the body pushes up, so the sign is chosen that makes the lab
 * vertical component positive at the sample where its magnitude is largest. */
#ifndef PITCHLAB_KIN_LOWER_H
#define PITCHLAB_KIN_LOWER_H

#include <stddef.h>

#include "kin/frames.h"

#define KIN_LOWER_WUR __attribute__((warn_unused_result))

enum kin_lower_status {
    KIN_LOWER_OK = 0,
    KIN_LOWER_EARG,    /* NULL pointer, zero size, bad rate */
    KIN_LOWER_ENAN,    /* a non-finite marker coordinate */
    KIN_LOWER_EGEOM,   /* coincident markers or corners, or axes that cannot be built */
    KIN_LOWER_ETYPE,   /* a plate type other than 1-4, or too few channels for its type */
    KIN_LOWER_ECAL,    /* type 4 without a usable calibration matrix (kin_lower_cal_columns) */
    KIN_LOWER_EEMPTY,  /* no finite sample */
    KIN_LOWER_NSTATUS
};

/* Static, never-NULL English message for a status (also for unknown codes). */
const char *kin_lower_strerror(int status);

/* The pelvis frame of one frame's markers (definition above); tol NULL for the defaults. */
int kin_lower_pelvis(const double lasi[3], const double rasi[3], const double lpsi[3],
                     const double rpsi[3], const kin_frames_tol *tol, kin_frames_frame *pelvis)
    KIN_LOWER_WUR;

/* Stride of a right-arm (mirrored) trial at one frame: d = lead_ankle - rear_ankle, the
 * horizontal part of d along the horizontal unit throw direction u is *length (m, + toward
 * the throw), and *angle = atan2(-(d . v), d . u) with v = Z x u (the glove side), so a
 * lead foot landing toward the throwing-arm side of the line (cross-body, closed) is
 * positive, as OBP's stride_angle.  EARG for a throw direction without horizontal part. */
int kin_lower_stride(const double rear_ankle[3], const double lead_ankle[3],
                     const double throw_dir[3], double *length, double *angle) KIN_LOWER_WUR;

/* Row length of a stored calibration matrix of n_cal entries for a plate of n_chan
 * channels: the side k of a square matrix when n_cal = k^2 with k >= n_chan (the C3D
 * layout), else n_chan when n_cal >= 3 n_chan (a matrix of n_chan columns, at least the
 * three force rows), else 0 (unusable). */
size_t kin_lower_cal_columns(size_t n_cal, size_t n_chan);

/* Lab ground reaction force of one plate: chan[c] (c < n_chan) points at the n samples of
 * the plate's c-th channel; cal (type 4 only, else ignored, may be NULL) holds n_cal
 * entries; corners 4 x 3 (lab, any length unit).  Writes grf (n x 3, N, lab) by the rules
 * above; a sample with a non-finite channel is NaN.  EEMPTY when no sample is finite. */
int kin_lower_plate_grf(int type, const double *const *chan, size_t n_chan, size_t n,
                        const double *cal, size_t n_cal, const double corners[12], double *grf)
    KIN_LOWER_WUR;

/* Peaks of one foot's ground reaction force, n samples (n x 3, N, lab, mirrored to a right
 * arm) at rate_hz: with u the horizontal throw direction and v = Z x u (glove side),
 *   x_max    = max of  s_x (F . u)  (s_x = +1 rear foot: push-off toward the throw;
 *                                    s_x = -1 lead foot: braking),
 *   y_max    = max of  s_y (F . v)  (s_y = -1 rear foot, +1 lead foot: each foot's
 *                                    lateral side, away from the body's midline),
 *   z_max    = max of  F_z,   mag_max = max |F|,
 *   rfd_max  = max of the central difference of |F| (N/s; one-sided at the ends),
 * each over the finite samples; at_mag the sample of mag_max, and angle_at_mag =
 * atan2(F_z, s_x (F . u)) there (rad): the force's elevation in the vertical plane of the
 * throw, from the push-off (rear) or braking (lead) direction, OBP's *_grf_angle_at_max.
 * EEMPTY without a finite sample. */
typedef struct kin_lower_peaks {
    double x_max, y_max, z_max, mag_max, rfd_max, angle_at_mag;
    size_t at_mag;
} kin_lower_peaks;

int kin_lower_grf_peaks(const double *grf, size_t n, double rate_hz, const double throw_dir[3],
                        int lead, kin_lower_peaks *out) KIN_LOWER_WUR;

#endif
