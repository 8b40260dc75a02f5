/* com.h - the legs and the whole body of a pitch for Driveline OpenBiomechanics' (OBP) lead-knee
 * and centre-of-gravity metrics (sql/poi_lower_body.sql documents the columns): hip joint
 * centres from the pelvis markers, knee and ankle joint centres from the lateral markers,
 * the knee's flexion, and the whole-body centre of mass of a 14-segment model.  A leaf: plain
 * arrays in, numbers out.  All points in the lab in metres, a left-hander already mirrored to
 * a right arm (MODEL.md 1), so the lead (glove-side) leg is the left one.
 *
 * Hip joint centre (Harrington et al. 2007, J Biomech 40:595-602, the regression on pelvis
 * width and depth alone): in the pelvis frame P of kin/lower.h (origin mid-ASIS, x anterior,
 * y left, z superior), with PW = |LASI - RASI| and PD = |mid-ASIS - mid-PSIS|,
 *   x = ap_pd PD + ap_0,   z = sup_pw PW + sup_0,   lateral = lat_pw PW + lat_0
 * (Harrington: -0.24 PD - 9.9 mm, -0.30 PW - 10.9 mm, 0.33 PW + 7.3 mm), the lateral
 * offset along +y for the left hip and -y for the right one.
 *
 * Knee and ankle joint centres (the chord construction of Vicon's Plug-in Gait): the joint
 * centre J lies in the plane of the proximal joint centre A, the segment's wand marker W and
 * the joint's lateral marker M, at the distance `offset` (half the joint's width plus the
 * marker's radius) from M, with the angle A-J-M a right angle; of the two such points, the
 * one on the other side of the line A-M from W (the wand sits on the lateral side of the
 * segment, the joint centre medial of the marker).  Knee: A = HJC, W = THI, M = KNE; ankle:
 * A = KJC, W = TIB, M = ANK.
 *
 * Knee flexion: with k the knee's axis to the body's left (unit(KNE - KJC) for the left
 * knee, its opposite for the right), t = HJC - KJC (thigh, up) and s = KJC - AJC (shank, up)
 * each projected on the plane normal to k, flexion = atan2((t x s) . k, t . s): 0 with the
 * leg straight, + when the ankle moves behind the thigh's line (flexion), - hyperextension.
 *
 * Thigh frame and hip angles: the thigh frame has its origin at the HJC, z = unit(HJC - KJC)
 * (proximal), y the knee's axis to the body's left (as for the flexion) made normal to z and
 * unit, x = y x z (anterior), so that it coincides with the pelvis frame in the anatomical
 * position.  The hip angles are the Cardan Y-X-Z decomposition R_thigh = R_pelvis Ry(a) Rx(b)
 * Rz(c), read with clinical signs: flexion = -a (the knee forward and up), abduction = b for
 * the left hip and -b for the right (the knee away from the midline), internal rotation = -c
 * for the left hip and c for the right (the thigh's front turned toward the midline).
 *
 * Whole-body centre of mass: 14 segments of de Leva (1996, J Biomech 29:1223, Table 4,
 * male), each of mass fraction m_s at the fraction c_s of the way from its proximal end
 * point to its distal one (kin_com_params), summed over the body and divided by the sum of
 * the fractions:
 *   head        the centroid of LFHD RFHD LBHD RBHD (de Leva measures from the vertex, which
 *               the markers do not give: c_head is not used)
 *   trunk       CLAV (the jugular notch, de Leva's suprasternale) -> midpoint of the HJCs
 *   upper arms  shoulder centre -> elbow centre: the throwing arm's GHJC (the stage's path)
 *               -> midpoint(RELB, REMP); the glove arm's shoulder centre is LSHO moved down
 *               the trunk's axis unit(C7 - T10) by glove_offset x |LSHO - LELB| (MODEL.md 2's
 *               offset rule), its elbow centre LELB (no medial marker on that side)
 *   forearms    elbow centre -> wrist centre (midpoint of WRA, WRB)
 *   hands       wrist centre -> FIN
 *   thighs      HJC -> KJC;   shanks  KJC -> ANK (de Leva's lateral malleolus);
 *   feet        HEE -> TOE.
 * A frame lacking any of these points has no centre of mass (NaN): the segments present are
 * never renormalised into a partial body. */
#ifndef PITCHLAB_KIN_COM_H
#define PITCHLAB_KIN_COM_H

#include <stddef.h>

#include "kin/frames.h"

#define KIN_COM_WUR __attribute__((warn_unused_result))

enum kin_com_status {
    KIN_COM_OK = 0,
    KIN_COM_EARG,   /* NULL pointer, zero size, bad rate, offset or parameter */
    KIN_COM_ENAN,   /* a non-finite point */
    KIN_COM_EGEOM,  /* coincident points, a wand on the line A-M, or an offset the geometry cannot hold */
    KIN_COM_ENOMEM, /* allocation failed */
    KIN_COM_NSTATUS
};

/* Static, never-NULL English message for a status (also for unknown codes). */
const char *kin_com_strerror(int status);

/* The 14 segment kinds of the centre-of-mass model (each limb kind counts twice). */
enum kin_com_segment {
    KIN_COM_HEAD, KIN_COM_TRUNK, KIN_COM_UPPER_ARM, KIN_COM_FOREARM, KIN_COM_HAND,
    KIN_COM_THIGH, KIN_COM_SHANK, KIN_COM_FOOT, KIN_COM_NSEG
};

/* Model constants (model_param; 017_body_com.sql names them and gives their sources). */
typedef struct kin_com_params {
    double hjc_ap_pd, hjc_ap_0, hjc_sup_pw, hjc_sup_0, hjc_lat_pw, hjc_lat_0; /* 1, m */
    double knee_offset_m, ankle_offset_m;  /* chord offsets: half the joint width + marker radius */
    double glove_offset;                   /* glove shoulder centre below LSHO, x |LSHO - LELB| */
    double mass[KIN_COM_NSEG];             /* fraction of body mass, one segment of the kind */
    double com[KIN_COM_NSEG];              /* centre-of-mass fraction from the proximal end */
} kin_com_params;

/* The model_param names of the fields of kin_com_params, and a pointer to field i of *p
 * (NULL past the last): the stage reads them by name without knowing the layout. */
size_t kin_com_param_count(void);
const char *kin_com_param_name(size_t i);
double *kin_com_param_slot(kin_com_params *p, size_t i);

/* Both hip joint centres of one frame (definition above). */
int kin_com_hjc(const double lasi[3], const double rasi[3], const double lpsi[3], const double rpsi[3],
                const kin_com_params *p, double left[3], double right[3]) KIN_COM_WUR;

/* The chord joint centre of A (proximal joint centre), W (wand), M (lateral marker) at
 * `offset` from M (definition above).  EGEOM when |M - A| <= offset or W is on the line A-M. */
int kin_com_chord(const double a[3], const double w[3], const double m[3], double offset, double jc[3]) KIN_COM_WUR;

/* Knee flexion (rad, definition above); left = 1 for the left knee, 0 for the right. */
int kin_com_knee_flexion(const double hjc[3], const double kjc[3], const double ajc[3], const double kne[3], int left,
                         double *flexion) KIN_COM_WUR;

/* The thigh frame of one hip (definition above); left = 1 for the left thigh. */
int kin_com_thigh(const double hjc[3], const double kjc[3], const double kne[3], int left, kin_frames_frame *thigh)
    KIN_COM_WUR;

/* Hip flexion, abduction and internal rotation (rad, definition above) of a thigh frame in a
 * pelvis frame (kin/lower.h's kin_lower_pelvis).  EGEOM when the thigh lies along the pelvis's
 * x axis (the decomposition's gimbal lock: flexion of 90 deg with the thigh turned 90 deg). */
int kin_com_hip(const double R_pelvis[9], const double R_thigh[9], int left, double ang[3]) KIN_COM_WUR;

/* The points of one frame the centre of mass needs (each a 3-vector; any NULL makes the
 * frame's centre of mass NaN). */
typedef struct kin_com_points {
    const double *head[4], *clav, *c7, *t10;
    const double *hjc_l, *hjc_r, *kjc_l, *kjc_r, *ank_l, *ank_r, *hee_l, *hee_r, *toe_l, *toe_r;
    const double *ghjc, *relb, *remp, *rwra, *rwrb, *rfin;
    const double *lsho, *lelb, *lwra, *lwrb, *lfin;
} kin_com_points;

/* The whole-body centre of mass of one frame (definition above) into com.  ENAN when a point
 * is NULL or non-finite, EGEOM when C7 and T10 coincide. */
int kin_com_body(const kin_com_points *pt, const kin_com_params *p, double com[3]) KIN_COM_WUR;

/* A whole trial: n frames at rate_hz; every marker n x 3 (NULL when the trial lacks it), ghjc
 * the throwing arm's GHJC path (n x 3), trunk_rotation the MODEL.md 3 trunk rotation (rad) at
 * trunk_rotation[i * rot_stride]; throw_dir the lab throw direction; fp, br, mir the frames of
 * foot plant, ball release and MIR (fp <= br <= mir < n), pkh the frame of peak knee height
 * or (size_t)-1. */
typedef struct kin_com_trial {
    size_t n;
    double rate_hz;
    const double *lasi, *rasi, *lpsi, *rpsi;
    const double *lthi, *lkne, *ltib, *lank, *lhee, *ltoe;
    const double *rthi, *rkne, *rtib, *rank, *rhee, *rtoe;
    const double *lfhd, *rfhd, *lbhd, *rbhd, *c7, *t10, *clav;
    const double *ghjc, *relb, *remp, *rwra, *rwrb, *rfin;
    const double *lsho, *lelb, *lwra, *lwrb, *lfin;
    const double *trunk_rotation;
    size_t rot_stride;
    const double *throw_dir;
    size_t fp, br, mir, pkh;
} kin_com_trial;

/* What kin_com_run finds (NaN where the markers or frames a value needs are missing):
 *   knee_flexion_fp, knee_flexion_br   lead (left) knee flexion at fp and br, rad;
 *   knee_ext_vel_fp, _br               its extension velocity (minus the flexion rate, central
 *                                      differences of the flexion series), rad/s, at fp, br;
 *   knee_ext_vel_max                   the largest extension velocity from fp to mir;
 *   knee_ext_fp_br                     knee_flexion_fp - knee_flexion_br (+ = the knee
 *                                      extended between foot plant and release), rad;
 *   cog_vel_max                        the largest velocity of the whole-body centre of mass
 *                                      along the horizontal throw direction (central
 *                                      differences of its path) from the first frame to br, m/s;
 *   cog_vel_pkh                        that velocity at pkh;
 *   torso_rotation_min                 the smallest trunk rotation (the counter-rotation) from
 *                                      the first frame to fp, rad;
 *   hip[leg][e][k]                     hip angle k (0 flexion, 1 abduction, 2 internal rotation,
 *                                      rad) of leg 0 (lead, left) or 1 (rear, right) at e = 0 (fp)
 *                                      or 1 (br). */
typedef struct kin_com_result {
    double knee_flexion_fp, knee_flexion_br, knee_ext_vel_fp, knee_ext_vel_br, knee_ext_vel_max, knee_ext_fp_br;
    double cog_vel_max, cog_vel_pkh, torso_rotation_min;
    double hip[2][2][3];
} kin_com_result;

/* Sets every value of *r to NaN (what a trial without the markers gets). */
void kin_com_result_nan(kin_com_result *r);

/* Fills *out; EARG for a NULL in, out or throw_dir, n < 3, a bad rate or parameter, or event
 * frames out of order or range, ENOMEM; a trial lacking markers is not an error (its values are NaN). */
int kin_com_run(const kin_com_trial *in, const kin_com_params *p, kin_com_result *out) KIN_COM_WUR;

#endif
