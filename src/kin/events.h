/* events.h - the four pitch events: lead-foot contact (FC), maximal external rotation
 * (MER), ball release (BR) and maximal internal rotation (MIR).
 *
 * Implements MODEL.md section 7 (dissertation 4.4.2, Fig. 52).  Frames are 0-based within
 * the trial; time_s = frame / rate.  Every threshold and window is a field of
 * kin_events_params (the stage fills them from model_param); nothing here has a default.
 *
 * FC, in order of precedence:
 *   1. "c3d_event": a C3D foot strike/contact event of the lead side (the caller found it,
 *      e.g. with kin_events_c3d_label, and converted it to a frame).
 *   2. "force_plate": the frame holding the first analog sample k whose |Fz| (lead-foot
 *      plate, N; magnitude because plates differ in the sign of z) exceeds
 *      fc_force_threshold_n; frame = floor(k / analog_per_frame).
 *   3. "marker_speed": leg lift is the frame at which the lead foot (mean height of the
 *      heel and toe markers given) is highest; FC is the first later frame at which the
 *      speed of every given foot marker is below fc_foot_speed_threshold_mps after having
 *      been at or above it at some frame after leg lift (so the slow apex of the lift itself
 *      is not taken).  Speeds by central differences (one-sided at the trial's ends and next
 *      to missing frames).
 * MER, "angle_extremum": the frame of the minimum GH axial angle (external rotation is
 *   negative) from FC to BR inclusive.
 * BR, in order of precedence:
 *   1. "ball_markers" (when ball marker arrays are given): d(k) = distance from the centroid
 *      of the ball markers valid at frame k to the hand end at k; the baseline is the median
 *      of the valid d over the br_baseline_frames frames before MER (MER - M .. MER - 1);
 *      BR is the first frame k >= MER - M with d(k) > baseline + br_distance_threshold_m.
 *      The search starts at the baseline because the baseline is what establishes that the
 *      ball is in the throwing hand; earlier frames (the ball in the glove during the
 *      wind-up) are never compared with it.
 *      When ball markers are given but BR cannot be found this way, the status says why;
 *      there is no silent fall-back to the next source.
 *   2. "c3d_event": a C3D release event.
 *   3. "wrist_speed_lag": the frame of peak wrist-centre speed from FC to the end, plus
 *      round(br_wrist_lag_s x rate) frames; flagged (estimated = 1).
 *   The circularity (BR's baseline needs MER, MER's window ends at BR) is resolved by
 *   iteration: a provisional MER is the minimum over FC .. FC + round(mer_window_s x rate)
 *   (clipped to the trial); then BR from that MER, then MER over FC .. BR; repeated until
 *   MER no longer changes, at most max_iterations times (KIN_EVENTS_ENOTCONV otherwise).
 *   For the other BR sources BR does not depend on MER and no iteration is needed.
 *   A BR before FC, from any source, is refused (KIN_EVENTS_EORDER).
 * MIR, "angle_extremum": the frame of the maximum GH axial angle in BR + 1 ..
 *   BR + round(mir_window_s x rate).  The window is clipped to the trial; a maximum on the
 *   clipped edge is not a proven extremum and gives KIN_EVENTS_EMIR.
 * Invalid samples (NaN) are skipped everywhere; an argmin/argmax tie takes the first frame.
 */
#ifndef PITCHLAB_KIN_EVENTS_H
#define PITCHLAB_KIN_EVENTS_H
#include <stddef.h>

/* Largest br_baseline_frames accepted: the baseline is sorted on the stack (8 KiB). */
#define KIN_EVENTS_MAX_BASELINE 1024

typedef enum { KIN_EVENTS_FC = 0, KIN_EVENTS_MER, KIN_EVENTS_BR, KIN_EVENTS_MIR, KIN_EVENTS_N } kin_events_id;

typedef enum {
    KIN_EVENTS_EVM_NONE = 0,
    KIN_EVENTS_EVM_FORCE_PLATE,     /* "force_plate" */
    KIN_EVENTS_EVM_C3D_EVENT,       /* "c3d_event" */
    KIN_EVENTS_EVM_MARKER_SPEED,    /* "marker_speed" */
    KIN_EVENTS_EVM_BALL_MARKERS,    /* "ball_markers" */
    KIN_EVENTS_EVM_WRIST_SPEED_LAG, /* "wrist_speed_lag" */
    KIN_EVENTS_EVM_ANGLE_EXTREMUM,  /* "angle_extremum" */
    KIN_EVENTS_EVM_PLATE_10PCT_BW,  /* "force_plate_10pct_bw" (FP10) */
    KIN_EVENTS_EVM_PLATE_100PCT_BW, /* "force_plate_100pct_bw" (FP100) */
    KIN_EVENTS_EVM_KNEE_HEIGHT,     /* "knee_marker_height" (PKH) */
    KIN_EVENTS_EVM_ANKLE_HEIGHT,    /* "ankle_marker_height" (PKH without a knee marker) */
    KIN_EVENTS_EVM_COUNT
} kin_events_method;

typedef enum {
    KIN_EVENTS_OK = 0,
    KIN_EVENTS_EINVAL,        /* NULL input, no frames, bad rate, or a ball without hand end */
    KIN_EVENTS_EPARAM,        /* a threshold or window negative, zero or not finite */
    KIN_EVENTS_ESIZE,         /* analog_per_frame 0 with a plate, or a C3D event frame outside the trial */
    KIN_EVENTS_ENOFCSRC,      /* no C3D foot contact, no plate and no foot markers */
    KIN_EVENTS_EFC,           /* the FC source never meets its criterion */
    KIN_EVENTS_ENOGH,         /* no GH axial angles */
    KIN_EVENTS_EMER,          /* no valid GH axial angle from FC to the window end */
    KIN_EVENTS_ENOBRSRC,      /* no ball markers, no C3D release and no wrist centre */
    KIN_EVENTS_EBRBASE,       /* fewer than br_baseline_frames frames before MER, or under half valid */
    KIN_EVENTS_EBR,           /* the BR source never meets its criterion inside the trial */
    KIN_EVENTS_ENOTCONV,      /* MER and BR did not settle within max_iterations */
    KIN_EVENTS_EORDER,        /* BR found before FC */
    KIN_EVENTS_EMIR,          /* no valid angle after BR, or the maximum lies on the trial's end */
    KIN_EVENTS_ECOUNT         /* number of codes; not an error */
} kin_events_status;

/* Inputs of one trial.  Point arrays are n_frames xyz triplets (flat row-major, metres, a
 * NaN coordinate marks a missing frame); any of them may be NULL when absent. */
typedef struct {
    size_t n_frames;
    double rate_hz;                  /* point rate */
    int has_c3d_foot_contact;        /* lead-side foot strike/contact event present */
    size_t c3d_foot_contact_frame;
    const double *plate_fz;          /* lead-foot plate vertical force, n_analog samples, N */
    size_t n_analog;
    size_t analog_per_frame;         /* analog samples per point frame */
    const double *lead_heel;
    const double *lead_toe;
    const double *gh_axial;          /* GH axial rotation, rad, clinical sign (internal +) */
    const double *ball1;             /* ball markers */
    const double *ball2;
    const double *hand_end;          /* WJC - L7 z_w (MODEL.md 7) */
    int has_c3d_release;
    size_t c3d_release_frame;
    const double *wrist;             /* wrist joint centre */
} kin_events_input;

typedef struct {
    double fc_force_threshold_n;        /* MODEL.md default 20 N */
    double fc_foot_speed_threshold_mps; /* MODEL.md default 0.2 m/s */
    double mer_window_s;                /* provisional MER window after FC (> 0) */
    size_t br_baseline_frames;          /* MODEL.md default 20; 1..KIN_EVENTS_MAX_BASELINE */
    double br_distance_threshold_m;     /* MODEL.md default 0.05 m */
    double br_wrist_lag_s;              /* >= 0 */
    double mir_window_s;                /* MODEL.md default 0.1 s */
    size_t max_iterations;              /* >= 1 */
} kin_events_params;

typedef struct {
    int found;               /* 1 when frame, time_s and method are set */
    size_t frame;
    double time_s;
    kin_events_method method;
    int estimated;           /* 1 for wrist_speed_lag: a flagged estimate */
} kin_events;

typedef struct {
    kin_events ev[KIN_EVENTS_N];
    size_t iterations;       /* MER/BR passes made (0 when BR did not need MER) */
} kin_events_set;

/* Message for a status code; never NULL. */
const char *kin_events_strerror(int status);

/* "FC", "MER", "BR", "MIR"; NULL for an unknown id. */
const char *kin_events_name(kin_events_id id);

/* "force_plate", "c3d_event", ...; "none" for KIN_EVENTS_EVM_NONE, NULL for unknown values. */
const char *kin_events_method_name(kin_events_method m);

/* Finds the four events by the rules above.  *out is always written: events found before
 * a failure keep found = 1 (FC, MER, BR and MIR are found in that order, except that MER
 * is only final once BR is), the rest found = 0.  Returns the status of the first event
 * that could not be found. */
int kin_events_find(const kin_events_input *in, const kin_events_params *p, kin_events_set *out)
    __attribute__((warn_unused_result));

/* ---- foot plant as Driveline's OpenBiomechanics (OBP) defines it ------------------------
 * Beside MODEL.md 7's FC, OBP's tables carry "foot contact" at 10 % and "foot plant" at
 * 100 % of body weight on the lead plate, and peak knee height of the leg lift:
 *   FP10  "force_plate_10pct_bw": the frame holding the first analog sample k of the lead
 *         plate with |Fz| >= 0.10 body_weight_n; frame = floor(k / analog_per_frame).
 *   FP100 "force_plate_100pct_bw": the frame holding the first sample at or after FP10's
 *         with |Fz| >= body_weight_n.
 *   PKH   "knee_marker_height" (else "ankle_marker_height"): the frame of the highest lab
 *         Z of the lead knee marker (else the lead ankle marker) over frames 0 ..
 *         pkh_last_frame; a maximum on either end of that window is not a peak of the leg
 *         lift (the trial starts after it, or the knee is still rising) and is not taken.
 * Each is found or not on its own; none is an error of the trial. */
typedef enum { KIN_EVENTS_FOOT_FP10 = 0, KIN_EVENTS_FOOT_FP100, KIN_EVENTS_FOOT_PKH, KIN_EVENTS_FOOT_N } kin_events_foot_event_id;

typedef struct {
    size_t n_frames;
    double rate_hz;
    const double *plate_fz;     /* lead-foot plate vertical force, n_analog samples, N; or NULL */
    size_t n_analog;
    size_t analog_per_frame;
    double body_weight_n;       /* > 0 and finite, else FP10 and FP100 are not searched */
    const double *lead_knee;    /* n_frames xyz, metres, lab (NaN = missing), or NULL */
    const double *lead_ankle;
    size_t pkh_last_frame;      /* last frame of the PKH search: the caller passes FC (or FP10) */
} kin_events_foot_input;

typedef struct {
    kin_events ev[KIN_EVENTS_FOOT_N];   /* found = 0 when not found; estimated is always 0 */
} kin_events_foot_set;

/* "FP10", "FP100", "PKH"; NULL for an unknown id. */
const char *kin_events_foot_event_name(kin_events_foot_event_id id);

/* Finds FP10, FP100 and PKH by the rules above; *out is always written.  Returns
 * KIN_EVENTS_EINVAL for NULL in/out, no frames or a bad rate, KIN_EVENTS_ESIZE for a plate
 * with analog_per_frame 0; an event that is not found is not an error. */
int kin_events_foot_events_find(const kin_events_foot_input *in, kin_events_foot_set *out)
    __attribute__((warn_unused_result));

typedef enum {
    KIN_EVENTS_C3D_LABEL_OTHER = 0,
    KIN_EVENTS_C3D_LABEL_FOOT_CONTACT, /* foot strike/contact of the lead side */
    KIN_EVENTS_C3D_LABEL_RELEASE       /* ball release */
} kin_events_c3d_label_kind;

/* Classifies a C3D event (EVENT:LABELS / EVENT:CONTEXTS) for a pitcher whose lead side is
 * lead_side ("Left" or "Right"), case-insensitively: a label containing "foot strike",
 * "foot contact", "foot_strike" or "foot_contact", or equal to "FS" or "FC", is a foot
 * contact of the lead side when the context names the lead side, or when the context is
 * empty or "General" and the label itself contains the lead side's word; a label
 * containing "release" is a release whatever the context.  Everything else is OTHER.
 * Returns KIN_EVENTS_EINVAL for NULL label, lead_side or kind (context may be NULL). */
int kin_events_c3d_label(const char *label, const char *context, const char *lead_side,
                        kin_events_c3d_label_kind *kind) __attribute__((warn_unused_result));

#endif
