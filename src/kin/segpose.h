/* segpose.h - MODEL.md 2 segment frames straight from 6-DOF segment poses (the C3D
 * ROTATION data of markerless systems such as Theia3D), for trials without markers.
 *
 * A pose is a rotation (columns = the segment's axes in the lab) and an origin.  Which pose
 * is which segment comes from a map (the built-in one knows Theia3D's labels); the pose's
 * axes are taken as the segment's MODEL.md 2 axes (x anterior, y left, z proximal) unless the
 * map names another convention.  From the poses of the throwing side:
 *   trunk    = the trunk pose (origin and axes as given);
 *   humerus  = the upper-arm pose, its origin the GHJC;
 *   EJC      = the forearm pose's origin, WJC = the hand pose's origin;
 *   forearm  = origin EJC, z = unit(EJC - WJC), y = the humerus y projected normal to z,
 *              x = y x z: MODEL.md 2's hinge frame, so pronation stays in the wrist's
 *              long-axis angle even when the vendor's forearm pose carries it;
 *   hand     = the hand pose (origin WJC).
 * Poses are smoothed like markers: each pose becomes four points (origin and the tips of
 * its unit axes), which the caller gap-fills and filters as marker trajectories, and
 * kin_segpose_from_points rebuilds an orthonormal frame from them.
 * A leaf: no SQLite, no allocation, no state. */
#ifndef PITCHLAB_KIN_SEGPOSE_H
#define PITCHLAB_KIN_SEGPOSE_H

#include <stddef.h>

#include "frames.h"

#define KIN_SEGPOSE_WUR __attribute__((warn_unused_result))
#define KIN_SEGPOSE_MAX_LABEL 63

enum kin_segpose_status {
    KIN_SEGPOSE_OK = 0,
    KIN_SEGPOSE_EARG,      /* NULL pointer or bad argument */
    KIN_SEGPOSE_ENAN,      /* a missing (non-finite) pose value */
    KIN_SEGPOSE_EDEGEN,    /* axes that do not span a frame, or coincident joint centres */
    KIN_SEGPOSE_EMAP,      /* a map text that cannot be parsed (why says where) */
    KIN_SEGPOSE_NSTATUS
};

/* Returns a static, never-NULL English message for a status. */
const char *kin_segpose_strerror(int status);

/* The segments a map names. */
typedef enum kin_segpose_segment {
    KIN_SEGPOSE_TRUNK = 0,
    KIN_SEGPOSE_PELVIS,
    KIN_SEGPOSE_R_UPPER_ARM,
    KIN_SEGPOSE_R_FOREARM,
    KIN_SEGPOSE_R_HAND,
    KIN_SEGPOSE_L_UPPER_ARM,
    KIN_SEGPOSE_L_FOREARM,
    KIN_SEGPOSE_L_HAND,
    KIN_SEGPOSE_R_FOOT,
    KIN_SEGPOSE_R_TOES,
    KIN_SEGPOSE_L_FOOT,
    KIN_SEGPOSE_L_TOES,
    KIN_SEGPOSE_N
} kin_segpose_segment;

/* Name of a segment as the map text spells it ("trunk", "r_upper_arm", ...); NULL when unknown. */
const char *kin_segpose_segment_name(kin_segpose_segment s);

typedef enum kin_segpose_axes {
    KIN_SEGPOSE_AXES_MODEL = 0,             /* pose x, y, z = MODEL.md 2 x, y, z */
    KIN_SEGPOSE_AXES_XRIGHT_YANT_ZPROX      /* pose x right, y anterior, z proximal */
} kin_segpose_axes;

typedef struct kin_segpose_map {
    char label[KIN_SEGPOSE_N][KIN_SEGPOSE_MAX_LABEL + 1]; /* "" = not mapped */
    kin_segpose_axes axes;
} kin_segpose_map;

/* Fills m with the built-in Theia3D labels (torso_4X4, pelvis_4X4, r_uarm_4X4, r_larm_4X4,
 * r_hand_4X4, l_uarm_4X4, l_larm_4X4, l_hand_4X4, r_foot_4X4, r_toes_4X4, l_foot_4X4,
 * l_toes_4X4) and the given axes. */
void kin_segpose_map_theia(kin_segpose_map *m, kin_segpose_axes axes);

/* Parses a pose_labels text: "theia", or "segment=LABEL;segment=LABEL;..." (segments as
 * kin_segpose_segment_name spells them, blanks around names ignored, later entries win), and
 * an axes name: "model" or "xright_yanterior_zproximal".  EMAP with why (n bytes) naming the
 * offending entry. */
int kin_segpose_map_parse(const char *labels, const char *axes, kin_segpose_map *m, char *why, size_t n)
    KIN_SEGPOSE_WUR;

/* One stored pose (013_poses.sql layout: x, y, z axes, origin in metres, 12 values) as a
 * frame in MODEL.md axes under the map's convention.  ENAN when a value is not finite. */
int kin_segpose_frame(const double pose[12], kin_segpose_axes axes, kin_frames_frame *out) KIN_SEGPOSE_WUR;

/* The four points of a frame: origin, origin + x, origin + y, origin + z (unit axes). */
void kin_segpose_points(const kin_frames_frame *f, double pts[12]);

/* The frame back from four (filtered) points: the origin, z = unit(p_z - o), y = (p_y - o)
 * made orthogonal to z and unit, x = y x z.  mirrored: the points were mirrored (lab Y -> -Y,
 * kin_frames_mirror_points) and y is negated, so that the frame is R' = M R M (M = diag(1, -1,
 * 1)), the frame markers give after the same mirror (x and z mirrored, y mirrored and
 * reversed).  ENAN / EDEGEN for missing or collapsed points. */
int kin_segpose_from_points(const double pts[12], int mirrored, kin_frames_frame *f) KIN_SEGPOSE_WUR;

/* The segments of MODEL.md 2 from the throwing side's trunk, upper-arm, forearm and hand
 * frames (in the right-arm view, already mirrored for a left-hander), as described at the
 * top.  min_len (m): shortest EJC-WJC distance and projected y accepted (EDEGEN below). */
int kin_segpose_segments(const kin_frames_frame *trunk, const kin_frames_frame *upper_arm, const kin_frames_frame *forearm,
                         const kin_frames_frame *hand, double min_len, kin_frames_segments *seg) KIN_SEGPOSE_WUR;

/* Widths and lengths poses do not give (model_param pose_*). */
typedef struct kin_segpose_dims {
    double trunk_length;  /* L1 without a pelvis pose */
    double trunk_radius;  /* L2 */
    double elbow_radius;  /* L3 */
    double wrist_radius;  /* L6 = L8 */
    double hand_length;   /* L7 */
} kin_segpose_dims;

/* L1..L8 of MODEL.md 4 over the valid frames: L1 = mean (GHJC - pelvis origin) . Z_T when
 * pelvis (n x 3, NaN where missing) is given and has frames, else d->trunk_length; L4 = mean
 * |GHJC - EJC|; L5 = mean |EJC - WJC|; L2, L3, L6, L7, L8 from d.  EDEGEN when no frame is
 * valid. */
int kin_segpose_lengths(const kin_frames_segments *seg, const unsigned char *valid, const double *pelvis, size_t n,
                        const kin_segpose_dims *d, double L[8]) KIN_SEGPOSE_WUR;

#endif
