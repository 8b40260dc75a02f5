/* whatif.h - the what-if change language and its application to a trial's inputs
 * (MODEL.md 10; the dissertation's 4.5, 5.5 and Tables 26-30; used by `pitchlab whatif`).
 *
 * Grammar (whitespace allowed between tokens; positions are 0-based byte offsets):
 *   change   := target op number [unit]
 *   target   := COORD | COORD "_velocity" | "body_mass" | MUSCLE "." PROP
 *   COORD    := trunk_tilt | trunk_lean | trunk_rotation | gh_abduction
 *             | gh_horizontal_abduction | gh_rotation | elbow_flexion | wrist_flexion
 *             | wrist_ulnar_deviation | wrist_pronation
 *   MUSCLE   := biceps | triceps | deltoid | pectoralis_major | infraspinatus
 *   PROP     := stiffness | damping | rest_length
 *   op       := "+=" | "-=" | "*=" | "="
 *   number   := [+-] digits [. digits] [(e|E) [+-] digits]   (also ".5"; no inf, nan, hex)
 *   unit     := deg | rad                    angles
 *             | dps | deg/s | rad/s          angular velocities
 *             | kg | lb                      body mass
 *             | cm | mm | m                  rest length
 *             | Ns/m                         damping
 * Rules: `*=` takes a bare factor (>= 0) and no unit; the other operators need the unit of
 * their target.  A velocity takes only += and -=.  A stiffness takes only *= (it scales
 * both springs K1 and K2 of the element: one number cannot say how to share an added
 * stiffness between them).  rest_length moves both rest lengths E1 and E2.  damping is mu.
 *
 * Applying a change:
 * - body mass and muscle properties change the arm's parameters (dyn_model_arm_param); every
 *   segment mass is a fraction of body_mass, so a body-mass factor c scales every rigid
 *   net moment by c.
 * - an angle change is applied through a smooth window w(t) in [0, 1]: with
 *   Delta(t) = d (for +=), -d (-=), (c - 1) q(t) (*=), v - q(t) (=),
 *       q' = q + w Delta,  qdot' = qdot + w' Delta + w Delta',
 *       qddot' = qddot + w'' Delta + 2 w' Delta' + w Delta'',
 *   so the changed velocity and acceleration are exactly the derivatives of the changed
 *   angle (given that qdot and qddot were those of q).
 * - a velocity change by d (+=; -d for -=) is the window itself as a bump:
 *       qdot' = qdot + d w,  q' = q + d W (W = integral of w from the window's start),
 *       qddot' = qddot + d w'.
 * The window (sim_whatif_window): 0 before rise_start, rising over [rise_start, rise_end] with
 * the quintic smoothstep S(s) = 10 s^3 - 15 s^4 + 6 s^5 (w, w' and w'' continuous), 1 up to
 * fall_start, falling by 1 - S to 0 at fall_end; sim_whatif_window_cycle places the ramps
 * just before foot contact and just after maximal internal rotation, so the whole pitch
 * cycle carries the full change.  Or `constant`: w = 1 over the whole trial (w' = w'' = 0,
 * W = t - t[0]).  Several changes apply in the order given, each to the previous result.
 *
 * Nothing here keeps state or prints. */
#ifndef PITCHLAB_SIM_WHATIF_H
#define PITCHLAB_SIM_WHATIF_H

#include <stddef.h>

#include "dyn/lagrange.h"
#include "dyn/model.h"

typedef enum {
    SIM_WHATIF_OK = 0,
    SIM_WHATIF_EINVAL,  /* NULL pointer, non-finite input */
    SIM_WHATIF_ESYNTAX, /* malformed change text (at *pos) */
    SIM_WHATIF_ENAME,   /* unknown coordinate, muscle or property (at *pos) */
    SIM_WHATIF_EOP,     /* operator not allowed for the target (at *pos) */
    SIM_WHATIF_EUNIT,   /* missing, unknown or wrong unit (at *pos) */
    SIM_WHATIF_EVALUE,  /* a value out of range: negative factor, a mass or length pushed <= 0 */
    SIM_WHATIF_ECOORD,  /* a coordinate beyond the trajectory's */
    SIM_WHATIF_EWINDOW, /* window times not finite or not ordered */
    SIM_WHATIF_EFULL,   /* more peak rows than the caller's capacity */
    SIM_WHATIF_EMODEL,  /* the (changed) arm does not build, or its dynamics fail at a frame */
    SIM_WHATIF_ENOMEM,
    SIM_WHATIF_NSTATUS
} sim_whatif_status;

typedef enum { SIM_WHATIF_ANGLE = 0, SIM_WHATIF_VELOCITY, SIM_WHATIF_BODY_MASS, SIM_WHATIF_MUSCLE } sim_whatif_target;
typedef enum { SIM_WHATIF_ADD = 0, SIM_WHATIF_SUB, SIM_WHATIF_MUL, SIM_WHATIF_SET } sim_whatif_op;
typedef enum { SIM_WHATIF_STIFFNESS = 0, SIM_WHATIF_DAMPING, SIM_WHATIF_REST_LENGTH } sim_whatif_prop;

typedef struct {
    int target;    /* sim_whatif_target */
    int op;        /* sim_whatif_op */
    size_t coord;  /* DYN_ARM_* coordinate (angle, velocity) */
    size_t muscle; /* DYN_ARM_* muscle */
    int prop;      /* sim_whatif_prop (muscle) */
    double value;  /* SI (rad, rad/s, kg, m, N s/m), or the factor of *= */
} sim_whatif_change;

typedef struct {
    int constant;  /* != 0: w = 1 over the whole trial, the times are ignored */
    double rise_start, rise_end, fall_start, fall_end; /* s; rise_start < rise_end <=
                                                          fall_start < fall_end */
} sim_whatif_window;

/* Component of a peak row: net, drive, or a muscle index (>= 0). */
enum { SIM_WHATIF_NET = -2, SIM_WHATIF_DRIVE = -1 };

/* One row of the baseline-vs-changed comparison: the signed value of largest magnitude
 * of one moment series over a frame range, before and after. */
typedef struct {
    size_t coord;
    int component;
    double baseline, changed;
    size_t baseline_frame, changed_frame;
} sim_whatif_peak;

/* Message for a status code; never NULL. */
const char *sim_whatif_strerror(int status);

/* Name of an arm coordinate in the language and in peak names (trunk_x, trunk_y, trunk_z
 * for the translations, which the language does not change); NULL beyond the arm's 13. */
const char *sim_whatif_coord_name(size_t coord);

/* Parses one change.  On error *pos (may be NULL) is where the problem starts and *out is
 * untouched. */
__attribute__((warn_unused_result))
int sim_whatif_parse(const char *text, sim_whatif_change *out, size_t *pos);

/* Applies a body-mass or muscle change to *p (angle and velocity changes leave it alone and
 * return SIM_WHATIF_OK).  SIM_WHATIF_EVALUE when the result would be a body mass <= 0, a rest
 * length <= 0 or a negative damping; *p is unchanged on error. */
__attribute__((warn_unused_result))
int sim_whatif_apply_param(const sim_whatif_change *c, dyn_model_arm_param *p);

/* Applies an angle or velocity change to a trajectory of nframe frames at times t
 * (strictly increasing), each of q, qdot, qddot nframe x ncoord row-major and changed in
 * place (body-mass and muscle changes return SIM_WHATIF_OK untouched).  SIM_WHATIF_ECOORD when the
 * change's coordinate is >= ncoord. */
__attribute__((warn_unused_result))
int sim_whatif_apply_motion(const sim_whatif_change *c, const sim_whatif_window *w, const double *t,
                        size_t nframe, size_t ncoord, double *q, double *qdot, double *qddot);

/* Checks that coordinate `coord` of q (nframe x ncoord row-major) stays within [lo, hi]
 * (a joint's range of motion, rad) at every frame whose mask entry is non-zero (mask NULL:
 * every frame).  SIM_WHATIF_OK when it does; SIM_WHATIF_EVALUE with *frame and *value (may be NULL)
 * set to the frame farthest outside (the first such; a non-finite value is the farthest);
 * SIM_WHATIF_EINVAL for bad arguments (lo > hi, a NaN bound, coord >= ncoord). */
__attribute__((warn_unused_result))
int sim_whatif_check_range(const double *q, const unsigned char *mask, size_t nframe, size_t ncoord, size_t coord,
                       double lo, double hi, size_t *frame, double *value);

/* The window with its ramps of length `ramp` (s, > 0) ending at foot contact t_fc and
 * starting at maximal internal rotation t_mir (t_fc <= t_mir). */
__attribute__((warn_unused_result))
int sim_whatif_window_cycle(double t_fc, double t_mir, double ramp, sim_whatif_window *w);

/* The window and its derivatives at t (any of the outputs may be NULL): w, w', w'' and
 * W = integral of w from rise_start (from t0 for a constant window). */
__attribute__((warn_unused_result))
int sim_whatif_window_eval(const sim_whatif_window *w, double t0, double t, double *w0, double *w1,
                       double *w2, double *integral);

/* Peak rows for frames [i0, i1) of two runs of inverse dynamics of the same model m
 * (base and changed: nframe results each): for every coordinate, net, drive and each
 * muscle that spans it (dyn_model_muscle_spans), in that order.  Non-finite values are
 * skipped (a peak of nothing is NaN, frame nframe).  *nrows gets the number of rows
 * needed; SIM_WHATIF_EFULL when that exceeds cap (rows then hold the first cap). */
__attribute__((warn_unused_result))
int sim_whatif_peaks(const dyn_model *m, const dyn_lagrange_result *base,
                 const dyn_lagrange_result *changed, size_t nframe, size_t i0, size_t i1,
                 sim_whatif_peak *rows, size_t cap, size_t *nrows);

/* "<coordinate>_<component>", component "net", "drive" or the muscle's name, into buf
 * (n bytes); SIM_WHATIF_EFULL when it does not fit, SIM_WHATIF_EINVAL for a bad row. */
__attribute__((warn_unused_result))
int sim_whatif_peak_name(const dyn_model *m, const sim_whatif_peak *row, char *buf, size_t n);

#endif
