/* frames.h - joint centres and segment frames of one motion-capture frame (MODEL.md 2),
 * the left-handed mirror (MODEL.md 1) and the trial-mean segment lengths and radii of the
 * four cylinders (MODEL.md 4, L1..L8).
 *
 * Inputs are marker positions in metres in the lab frame, already mapped to the Appendix B
 * names of a right arm (a left-handed trial is mirrored with kin_frames_mirror_* first and
 * its L/R labels swapped by the caller).  A frame is an origin plus a rotation whose columns
 * are the segment's x, y, z axes in the lab, as a flat row-major double[9] (the convention
 * of cardan.h).  Degenerate geometry returns a status; no output is NaN on success.
 * Nothing here allocates or keeps state. */
#ifndef PITCHLAB_KIN_FRAMES_H
#define PITCHLAB_KIN_FRAMES_H

#include <stddef.h>

#define KIN_FRAMES_WUR __attribute__((warn_unused_result))

/* Status codes of this module; 0 is success.  kin_frames_strerror() names each. */
enum kin_frames_status {
    KIN_FRAMES_OK = 0,
    KIN_FRAMES_EARG,        /* NULL pointer or invalid tolerance */
    KIN_FRAMES_ENAN,        /* a non-finite marker coordinate */
    KIN_FRAMES_ECOINCIDENT, /* two markers (or centres) closer than min_len: no direction */
    KIN_FRAMES_ECOLLINEAR,  /* a lateral direction parallel to the long axis: axis undefined */
    KIN_FRAMES_EPARALLEL,   /* the trunk lines T10-CLAV and C7-STRN nearly parallel */
    KIN_FRAMES_EEMPTY,      /* no frame usable for a trial mean */
    KIN_FRAMES_NSTATUS
};

/* Returns a static, never-NULL English message for a status (also for unknown codes). */
const char *kin_frames_strerror(int status);

/* The Appendix B markers the frames use, metres, lab frame. */
typedef struct kin_frames_markers {
    double c7[3], t10[3], clav[3], strn[3];  /* trunk */
    double rsaa[3], rsac[3], rspc[3];        /* shoulder cluster (GHJC, offset fallback) */
    double relb[3], remp[3];                 /* lateral and medial epicondyles */
    double rwra[3], rwrb[3];                 /* thumb-side and little-finger-side styloids */
    double rfin[3];                          /* hand end */
} kin_frames_markers;

/* One segment frame: origin and axes (columns of R) in the lab. */
typedef struct kin_frames_frame {
    double o[3];
    double R[9];
} kin_frames_frame;

/* Everything kin_frames_build derives from one frame's markers and the GHJC. */
typedef struct kin_frames_segments {
    double ejc[3];       /* elbow joint centre, midpoint(RELB, REMP) */
    double wjc[3];       /* wrist joint centre, midpoint(RWRA, RWRB) */
    kin_frames_frame trunk;     /* origin: midpoint of the closest points of the two trunk lines */
    kin_frames_frame humerus;   /* origin: GHJC */
    kin_frames_frame forearm;   /* origin: EJC */
    kin_frames_frame hand;      /* origin: WJC */
} kin_frames_segments;

/* Tolerances of the geometric checks (stored beside results by the caller). */
typedef struct kin_frames_tol {
    double min_len;  /* shortest vector (m) that still defines a direction */
    double min_sin;  /* smallest sine of the angle between two vectors that are not parallel */
} kin_frames_tol;

/* Defaults: 0.1 mm and sin(0.5 deg) (markers are a few cm apart; a direction built from
 * nearly parallel vectors amplifies marker noise by 1 / sin). */
#define KIN_FRAMES_TOL_DEFAULT ((kin_frames_tol){1e-4, 8.7265e-3})

/* Midpoint of the closest points of line a0-a1 and line b0-b1 (the trunk origin uses
 * T10-CLAV and C7-STRN).  ECOINCIDENT when a line's two points are within min_len,
 * EPARALLEL when the lines' directions make an angle with sine below min_sin. */
int kin_frames_line_midpoint(const double a0[3], const double a1[3], const double b0[3],
                             const double b1[3], const kin_frames_tol *tol, double mid[3])
    KIN_FRAMES_WUR;

/* Trunk frame: origin as kin_frames_line_midpoint(T10, CLAV, C7, STRN); Z = unit(C7 - T10),
 * Y = unit(Z x (CLAV - C7)), X = Y x Z.  ECOLLINEAR when CLAV - C7 is parallel to Z. */
int kin_frames_trunk(const kin_frames_markers *m, const kin_frames_tol *tol, kin_frames_frame *trunk)
    KIN_FRAMES_WUR;

/* Elbow and wrist joint centres (midpoints of the epicondyles and of the styloids).
 * ECOINCIDENT when either pair is within min_len (a marker was duplicated). */
int kin_frames_joint_centres(const kin_frames_markers *m, const kin_frames_tol *tol, double ejc[3],
                             double wjc[3]) KIN_FRAMES_WUR;

/* Humerus frame: origin GHJC; z = unit(GHJC - EJC); y = REMP - RELB made normal to z, unit;
 * x = y x z. */
int kin_frames_humerus(const double ghjc[3], const double ejc[3], const double relb[3],
                       const double remp[3], const kin_frames_tol *tol, kin_frames_frame *humerus)
    KIN_FRAMES_WUR;

/* Forearm frame: origin EJC; z = unit(EJC - WJC); y = y of the humerus made normal to z,
 * unit (the hinge axis); x = y x z.  humerus must come from kin_frames_humerus. */
int kin_frames_forearm(const double ejc[3], const double wjc[3], const kin_frames_frame *humerus,
                       const kin_frames_tol *tol, kin_frames_frame *forearm) KIN_FRAMES_WUR;

/* Hand frame: origin WJC; z = unit(WJC - RFIN); y = RWRB - RWRA made normal to z, unit;
 * x = y x z. */
int kin_frames_hand(const double wjc[3], const double rfin[3], const double rwra[3],
                    const double rwrb[3], const kin_frames_tol *tol, kin_frames_frame *hand)
    KIN_FRAMES_WUR;

/* All of the above for one frame, given the GHJC in the lab (see ghjc.h for placing it).
 * tol may be NULL for KIN_FRAMES_TOL_DEFAULT.  On failure *out is unspecified. */
int kin_frames_build(const kin_frames_markers *m, const double ghjc[3], const kin_frames_tol *tol,
                     kin_frames_segments *out) KIN_FRAMES_WUR;

/* Left-handed mirror (MODEL.md 1): negates the lab Y coordinate of n points stored as a flat
 * n x 3 array, in place.  The L/R label swap and the mirror of the throw direction (pass a
 * mirrored throw direction to kin_cardan_trunk) are the caller's.  NaN stays NaN. */
void kin_frames_mirror_points(double *xyz, size_t n);

/* The same mirror applied to every marker of m. */
void kin_frames_mirror_markers(kin_frames_markers *m);

/* Trial-mean segment lengths and radii of MODEL.md 4, metres, written to L[0..7] = L1..L8:
 *   L1 = mean (GHJC - trunk origin) . Z_T        L2 = mean |CLAV - C7| / 2
 *   L3 = mean |RELB - REMP| / 2                  L4 = mean |GHJC - EJC|
 *   L5 = mean |EJC - WJC|                        L6 = mean |RWRA - RWRB| / 2
 *   L7 = 2 mean |WJC - RFIN|                     L8 = L6
 * over the n frames whose valid[i] is non-zero (valid may be NULL: all) and whose inputs are
 * all finite; m, seg and ghjc (flat n x 3) are per-frame arrays, seg from kin_frames_build.
 * *n_used (may be NULL) receives the count.  EEMPTY when no frame qualifies. */
int kin_frames_lengths(const kin_frames_markers *m, const kin_frames_segments *seg, const double *ghjc,
                       const unsigned char *valid, size_t n, double L[8], size_t *n_used)
    KIN_FRAMES_WUR;

#endif
