/* trial.h - the kinematics of one trial on plain arrays (MODEL.md 1-3, 6, 7): markers (or
 * segment poses) in, angles, rates, segment lengths, the GHJC, the trial-mean landmarks the
 * dynamics need, events, the pitch cycle and OBP's lower-body measures out.
 *
 * This is the whole per-trial computation of `pitchlab compute`: the stage
 * (src/compute/compute_kin.c) reads a trial's rows into a kin_trial_input, calls
 * kin_trial_compute and writes the kin_trial_result back.  In order: absurd jumps are
 * refused, a left-hander is mirrored (lab Y -> -Y), gaps up to max_gap are filled and every
 * trajectory low-passed (MODEL.md 6); per frame the joint centres, trunk frame, GHJC
 * (functional from the session's fit, else the MODEL.md 2 offset), segment frames and the
 * Cardan angles of MODEL.md 3; the trial-mean lengths L1..L8; the angles unwrapped and
 * differentiated (central differences or smoothing spline); the segments' angular
 * velocities; for a pitch the events of MODEL.md 7, the pitch cycle, the peak velocities and
 * OBP's foot events and lower-body measures (kin/events.h, kin/lower.h, kin/com.h).
 *
 * The trial-mean landmarks in the trunk frame (MODEL.md 4 and 5: the GHJC, RSAC, CLAV and
 * RSAA that place the arm's base and the muscle origins) are computed here so the dynamics
 * read no marker: RSAC, CLAV and RSAA are averaged from the unfiltered markers over the
 * frames whose kinematics are valid and whose trunk, shoulder and elbow markers are all
 * present (the trunk frame built from those same unfiltered markers); the GHJC is the
 * trial mean of its per-frame path.  A trial without RSAA (Plug-in-Gait and OBP marker sets
 * carry no shoulder cluster) and a markerless trial take RSAA at the pose_rsaa_* offset from
 * the trial-mean GHJC; a markerless trial takes RSAC and CLAV at their pose_ offsets too.
 *
 * Leaf module: no SQLite, no printing, no global state.  Inputs are only read; every array
 * of a result is allocated here and freed by kin_trial_result_free. */
#ifndef PITCHLAB_KIN_TRIAL_H
#define PITCHLAB_KIN_TRIAL_H

#include <stddef.h>

#include "kin/com.h"
#include "kin/events.h"
#include "kin/gapfill.h"
#include "kin/ghjc.h"
#include "kin/lower.h"
#include "kin/segpose.h"

#define KIN_TRIAL_NQ 13   /* skeletal coordinates (MODEL.md 3): trunk x y z, then 10 angles */
#define KIN_TRIAL_NANG 10 /* the angles among them: coordinates 3..12 */
#define KIN_TRIAL_NSEG 4  /* trunk, humerus, forearm, hand */

/* The model markers a trial may carry, by index (names by kin_trial_marker_name).  The first
 * KIN_TRIAL_NREQ are the upper-body markers of MODEL.md 2; RSAA and RSPC among them are not
 * required (without them the GHJC is the offset of MODEL.md 2). */
typedef enum kin_trial_marker {
    KIN_TRIAL_TM_C7, KIN_TRIAL_TM_T10, KIN_TRIAL_TM_CLAV, KIN_TRIAL_TM_STRN, KIN_TRIAL_TM_RSAA, KIN_TRIAL_TM_RSAC, KIN_TRIAL_TM_RSPC, KIN_TRIAL_TM_RELB,
    KIN_TRIAL_TM_REMP, KIN_TRIAL_TM_RWRA, KIN_TRIAL_TM_RWRB, KIN_TRIAL_TM_RFIN,
    KIN_TRIAL_TM_LHEE, KIN_TRIAL_TM_LTOE, KIN_TRIAL_TM_BALL1, KIN_TRIAL_TM_BALL2,
    KIN_TRIAL_TM_LKNE, KIN_TRIAL_TM_LANK, KIN_TRIAL_TM_RANK, KIN_TRIAL_TM_LASI, KIN_TRIAL_TM_RASI, KIN_TRIAL_TM_LPSI, KIN_TRIAL_TM_RPSI,
    /* kin/com.h: the legs, the head and the glove-side arm */
    KIN_TRIAL_TM_LTHI, KIN_TRIAL_TM_LTIB, KIN_TRIAL_TM_RTHI, KIN_TRIAL_TM_RKNE, KIN_TRIAL_TM_RTIB, KIN_TRIAL_TM_RHEE, KIN_TRIAL_TM_RTOE, KIN_TRIAL_TM_LFHD,
    KIN_TRIAL_TM_RFHD, KIN_TRIAL_TM_LBHD, KIN_TRIAL_TM_RBHD, KIN_TRIAL_TM_LSHO, KIN_TRIAL_TM_LELB, KIN_TRIAL_TM_LWRA, KIN_TRIAL_TM_LWRB, KIN_TRIAL_TM_LFIN,
    KIN_TRIAL_TM_COUNT
} kin_trial_marker;
#define KIN_TRIAL_NREQ 12

/* The model name of marker m ("C7", ..., "RPSI"); NULL outside the enum. */
const char *kin_trial_marker_name(int m);

/* The settings (model_param values, checked by the caller). */
typedef struct kin_trial_params {
    size_t max_gap;             /* frames a cubic spline may fill */
    double cutoff_hz;           /* low-pass cutoff of the markers; 0 = no filter (kin/filter.h) */
    int filter_order;           /* of the whole zero-lag filter: even, 2 .. 2 KIN_FILTER_MAX_ORDER */
    int spline;                 /* 1: derivatives by smoothing spline, 0: central differences */
    double spline_cutoff_hz;
    double ghjc_offset_factor;  /* MODEL.md 2 offset GHJC */
    kin_ghjc_opts ghjc_opts;    /* the functional fit */
    kin_events_params ev;
    size_t cycle_points;
    int landmark;               /* 1: landmark-registered cycle at the two percentages below */
    double landmark_mer_pct, landmark_br_pct;
    double jump_max_m;          /* a marker moving further between frames is absurd data */
    double gravity;             /* m/s^2, for the body weight of OBP's foot events */
    double grf_cutoff_hz;       /* low-pass cutoff of the ground reaction forces */
    kin_segpose_dims pose_dims; /* markerless trials: what poses do not give */
    double pose_lm[3][3];       /* RSAC, CLAV, RSAA minus the GHJC in the trunk frame (pose_*_m) */
    kin_com_params com;         /* the lead knee and the centre of mass (kin/com.h) */
} kin_trial_params;

/* The session's functional GHJC (kin_trial_ghjc_fit): the centre in the cluster frame. */
typedef struct kin_trial_ghjc {
    int functional;             /* 0: none, every trial uses the offset */
    double centre[3];
} kin_trial_ghjc;

/* One trial's inputs, all read-only. */
typedef struct kin_trial_input {
    size_t n;                   /* frames, >= 3 */
    double rate;                /* point rate, Hz, > 0 */
    int is_pitch;               /* events, cycle and lower body only for a pitch */
    int left;                   /* a left-hander: mirrored here */
    double throw_dir[3];        /* unit lab axis of the throw, already mirrored for a left-hander */
    /* Markers by kin_trial_marker, n x 3 each in metres in the lab as stored (not mirrored),
     * NaN for a missing sample, NULL when the trial has none of that name. */
    const double *mk[KIN_TRIAL_TM_COUNT];
    /* A markerless trial: the four points (kin_segpose_points) of the throwing side's trunk,
     * upper-arm, forearm and hand poses, n x 12 each, and the pelvis origin (n x 3, may be
     * NULL); all NULL for a marker trial.  Not mirrored. */
    const double *pose[KIN_TRIAL_NSEG];
    const double *pelvis;
    const kin_trial_ghjc *ghjc; /* NULL or not functional: the offset GHJC */
    /* Pitch events from the file (C3D events). */
    int has_fc_event, has_release;
    size_t fc_event_frame, release_frame;
    /* The lead-foot plate's vertical force (n_analog samples, analog_per_frame a frame), or NULL. */
    const double *fz;
    size_t n_analog, analog_per_frame;
    /* The lab ground reaction force under the lead [0] and rear [1] feet, n_grf x 3 at
     * analog_rate, not yet mirrored nor filtered, or NULL. */
    const double *grf[2];
    size_t n_grf;
    double analog_rate;
    double mass_kg, height_m;   /* the pitcher's, NaN when not measured */
} kin_trial_input;

/* OBP's lower-body measures (008_lower_body.sql documents each). */
typedef struct kin_trial_lower {
    int fp_is_fp100;            /* foot plant is FP100 (else FC) */
    size_t fp_frame;
    double stride, stride_angle, pelvis[3], sep_fp, sep_max, pelvis_vel_max, pelvis_to_torso_s;
    kin_lower_peaks peak[2];    /* lead, rear */
    int has_peak[2];
    kin_com_result com;         /* lead knee, centre of mass, hips (kin/com.h; NaN when not computed) */
} kin_trial_lower;

/* One trial's results.  Arrays are NULL when the step that makes them was not reached. */
typedef struct kin_trial_result {
    int failed;                 /* the trial cannot be computed: reason says why */
    char reason[512];
    int ghjc_functional;        /* the GHJC came from the session's fit (else the offset, or poses) */
    int no_cluster;             /* RSAA or RSPC absent (a marker trial) */
    kin_gapfill_stats gaps;         /* summed over the body markers */
    size_t frames_invalid;
    double L[8];                /* L1..L8, m */
    double *q, *qd, *qdd;       /* n x 13: coordinates (unwrapped), their first and second rates */
    double *omega;              /* n x 4 x 3: segment angular velocities in the lab */
    double *ghjc_path;          /* n x 3: the GHJC in the lab (mirrored for a left-hander) */
    unsigned char *valid;       /* n: the frame's segment frames could be built */
    double ghjc_trunk[3];       /* trial-mean GHJC in the trunk frame */
    /* Trial-mean landmarks in the trunk frame (see the top of this file).  has_landmarks = 0
     * when no frame has them (landmark_note then says why); landmark_note otherwise names
     * their source. */
    int has_landmarks;
    double rsac[3], clav[3], rsaa[3];
    char landmark_note[200];
    /* A pitch: events, cycle (cycle_points x 20: the 10 angles, then their 10 rates), peaks. */
    int events_ok;
    char events_reason[300];
    kin_events_set ev;
    double pct[KIN_EVENTS_N];
    double *cycle;
    double peak_ir, peak_elbow_ext; /* rad/s over FC..MIR */
    kin_events_foot_set foot;          /* FP10, FP100, PKH */
    double foot_pct[KIN_EVENTS_FOOT_N];
    int has_lower;
    kin_trial_lower lb;
} kin_trial_result;

/* A thread's workspaces (the filter designed for the last rate seen, the smoothing-spline
 * workspace); one per thread, reused across trials, never shared between threads at once.
 * kin_trial_ws_alloc returns 0 with *out, or -1 (out of memory); kin_trial_ws_free accepts
 * NULL. */
typedef struct kin_trial_ws kin_trial_ws;
int kin_trial_ws_alloc(kin_trial_ws **out) __attribute__((warn_unused_result));
void kin_trial_ws_free(kin_trial_ws *w);

/* A stored pose series (013_poses.sql: n frames x 13 floats, the rotation's three axes, the
 * origin, the reliability) as kin_trial_input wants it: the four points of
 * kin_segpose_points per frame (out: n x 12), or with origin_only the origin alone (n x 3);
 * NaN at frames without a pose (negative reliability) or whose axes make no frame. */
void kin_trial_pose_points(const float *samples, size_t n, kin_segpose_axes axes, int origin_only, double *out);

/* The poses of a markerless trial by the map's labels (m): of nrows stored pose series
 * (label[r], samples[r]: n frames x 13 floats each, 013_poses.sql), the first whose label the
 * map gives the throwing side's (left != 0: the left arm's) trunk, upper arm, forearm and
 * hand go to pose[] as their four points (n x 12 each, kin_trial_pose_points), the pelvis's
 * to *pelvis as its origin (n x 3, NULL when the map or the rows lack it), and the lead
 * foot's and toes' origins (n x 3) to *heel and *toe where these are NULL: they stand in for
 * the heel and toe markers of the foot-contact search.  Returns 0 with the outputs allocated
 * (the caller frees them), 1 when one of the four arm and trunk segments is not there
 * (nothing allocated, *heel and *toe untouched), -1 when out of memory (likewise). */
int kin_trial_poses(const kin_segpose_map *m, int left, size_t n, const char *const *label,
                    const float *const *samples, size_t nrows, double *pose[KIN_TRIAL_NSEG], double **pelvis,
                    double **heel, double **toe) __attribute__((warn_unused_result));

/* The unit throw direction of a trial stored as "+X", "-X", "+Y" or "-Y" (trial.throw_dir;
 * any other second character reads as X), mirrored for a left-handed pitcher (left != 0) as
 * the markers are: y negated. */
void kin_trial_throw_dir(const char *dir, int left, double out[3]);

/* The lead-foot plate among nplates vertical-force series (fz[k], n[k] samples; NULL for a
 * plate that could not be read), MODEL.md 7: of the plates whose |Fz| ever exceeds threshold
 * the one loaded last (the rear foot stands on its plate from the start, the lead foot lands
 * later; a tie goes to the later plate), else the first readable plate.  Returns its index,
 * -1 when no plate is readable. */
int kin_trial_lead_plate(const double *const *fz, const size_t *n, size_t nplates, double threshold);

/* The plates under the lead [0] and rear [1] feet among nplates lab ground reaction forces
 * (grf[k]: n[k] x 3, NULL when unreadable), for OBP's lower-body measures: only plates whose
 * vertical force exceeds threshold count; taken in order, a plate loaded no earlier than the
 * lead so far becomes the lead (the lead so far becoming the rear when it was loaded before
 * the rear so far), another of the lead's length loaded before the rear so far becomes the
 * rear.  pick[] gets the indices, -1 for none; a rear whose length is not the lead's is none. */
void kin_trial_foot_plates(const double *const *grf, const size_t *n, size_t nplates, double threshold, int pick[2]);

/* Names the required markers in->mk lacks and the frames they define into why ("missing
 * marker(s) RWRB: no wrist centre WJC and forearm frame F (from RWRA RWRB), ..."), with
 * `source` in parentheses after the list.  Returns 1 when some are missing, else 0. */
int kin_trial_missing(const double *const mk[KIN_TRIAL_TM_COUNT], const char *source, char *why, size_t nwhy);

/* Computes trial in into *r (zeroed first).  Returns 0 when the trial was computed (events
 * may still be missing: r->events_ok), -1 with r->failed and r->reason when it could not be
 * (its data, or memory).  r is freed with kin_trial_result_free in either case. */
int kin_trial_compute(const kin_trial_params *p, const kin_trial_input *in, kin_trial_ws *ws, kin_trial_result *r);

/* kin_trial_compute with the markers handed over instead of copied: mk[m] (n x 3 from
 * malloc, what in->mk[m] would point to; in->mk is not read) become the computation's own
 * work copies, so the caller's arrays are changed (mirrored, filled, filtered) and freed
 * here, and mk[] is all NULL on return.  The results are those of kin_trial_compute. */
int kin_trial_compute_take(const kin_trial_params *p, const kin_trial_input *in, double *mk[KIN_TRIAL_TM_COUNT],
                           kin_trial_ws *ws, kin_trial_result *r);

/* Frees the arrays of r (not r); NULL is accepted. */
void kin_trial_result_free(kin_trial_result *r);

/* The functional GHJC of a range-of-motion or model trial (MODEL.md 2): prepares its
 * markers as kin_trial_compute does (in->ghjc is ignored) and fits the point fixed in the
 * shoulder cluster.  Returns 0 with *fit, or -1 with why (no cluster, bad data, no fit). */
int kin_trial_ghjc_fit(const kin_trial_params *p, const kin_trial_input *in, kin_trial_ws *ws, kin_ghjc_fit *fit,
                       char *why, size_t nwhy);

#endif
