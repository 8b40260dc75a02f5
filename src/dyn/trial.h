/* trial.h - the dynamics of one trial and one model on plain arrays (MODEL.md 3-5, 4b, 7).
 *
 * This is the whole per-trial computation of the dynamics stage (src/compute/compute_dyn.c):
 * the stage reads a trial's stored kinematics (coordinates, their rates, the frames' validity,
 * L1..L8, the trial-mean landmarks in the trunk frame, the events) and the pitcher's
 * anthropometrics into a dyn_trial_input, calls dyn_trial_compute once per model and writes
 * the dyn_trial_result back.  dyn_trial_compute builds the four-body arm (src/dyn/model.h:
 * masses from the body mass and the segment table's fractions, measured widths winning over
 * the markers' radii, the ball while held when the model's ball setting is on, the five
 * muscle elements with their default laws, the named set's constants and the attachments of
 * MODEL.md 5), runs dyn_lagrange_inverse and dyn_newton_inverse on every frame (the lab of
 * the arm is the heading frame of the throw), resolves the Newton-Euler pass into joint
 * loads and powers (src/dyn/loads.h), normalises moments and loads to the pitch cycle
 * (src/kin/cycle.h) and reduces the loads to peaks, energies and the arm slot.
 *
 * Leaf module: no SQLite, no printing, no global state.  Inputs are only read; the arrays
 * of a result are allocated here and freed by dyn_trial_result_free. */
#ifndef PITCHLAB_DYN_TRIAL_H
#define PITCHLAB_DYN_TRIAL_H

#include <stddef.h>

#include "dyn/loads.h"
#include "dyn/model.h"
#include "dyn/muscle.h"

#define DYN_TRIAL_NQ DYN_MODEL_ARM_NCOORD    /* 13 skeletal coordinates, MODEL.md 3's order */
#define DYN_TRIAL_NM DYN_MODEL_ARM_NMUSCLE   /* 5 muscle elements: biceps, triceps, deltoid, pectoralis major, infraspinatus */
#define DYN_TRIAL_NCYC 4               /* coordinates of the cycle: GH abduction, horizontal abduction, axial, elbow */
#define DYN_TRIAL_NKIND (2 + DYN_TRIAL_NM) /* per coordinate: net, drive, one per muscle */
#define DYN_TRIAL_NCYCCOL (DYN_TRIAL_NCYC * DYN_TRIAL_NKIND)

/* The two models (MODEL.md 4): they differ in the engine whose Q is reported as `net` (the
 * other one is the check) and in their ball setting. */
typedef enum dyn_trial_model { DYN_TRIAL_LAGRANGE = 0, DYN_TRIAL_NEWTON = 1 } dyn_trial_model;

/* "lagrange", "newton"; NULL outside the enum. */
const char *dyn_trial_model_name(int model);

/* The coordinates of the cycle columns, in order (DYN_MODEL_ARM_GH_ABD, ...). */
extern const size_t dyn_trial_cycle_coord[DYN_TRIAL_NCYC];

/* The settings (model_param values, checked by the caller). */
typedef struct dyn_trial_params {
    double gravity;             /* m/s^2, >= 0 */
    double frac[4];             /* mass fractions of the trunk, upper arm, forearm, hand */
    double ball_mass;           /* kg */
    int ball_on[2];             /* per model: the ball rides with the hand until release */
    dyn_muscle_default_in law_in; /* the default law's constants (pcsa, rest length set per muscle) */
    double pcsa[DYN_TRIAL_NM], rest[DYN_TRIAL_NM]; /* cm^2, m */
    double rest_ref;            /* upper-arm length the rest lengths refer to (0: no scaling) */
    double bi_z, tri_z, delt_y, delt_z, pec_x, pec_z, infra_o[3], infra_i[2]; /* attachments (muscle_*) */
    int set_has[DYN_TRIAL_NM][3]; /* a named set gives K1, K2, mu of this muscle */
    double set_val[DYN_TRIAL_NM][3];
    size_t cycle_points;
} dyn_trial_params;

/* One trial's inputs, all read-only. */
typedef struct dyn_trial_input {
    size_t n;                   /* frames */
    double rate;                /* point rate, Hz */
    const double *q, *qd, *qdd; /* n x 13, the kinematics' coordinates and rates in the lab */
    const unsigned char *valid; /* n */
    double H[9];                /* the heading frame of the throw (kin_cardan_heading) */
    double L[8];                /* L1..L8 of the kinematics, m */
    double mass;                /* body mass, kg (> 0) */
    double elbow_width, wrist_width; /* measured, m; NaN when not measured */
    double ghjc[3], rsac[3], clav[3], rsaa[3]; /* trial means in the trunk frame, m */
    /* With the ghjc_path option: the GHJC in T per frame and its first and second rates
     * (dyn_trial_ghjc_path), n x 3 each; NULL otherwise (the arm's base is ghjc). */
    const double *gpath, *gvel, *gacc;
    int is_pitch;
    int have_events;            /* FC, MER, BR, MIR all found */
    size_t ev_frame[4];         /* FC, MER, BR, MIR */
    double ev_pct[4];
    long long fp100;            /* frame of OBP's foot plant, or -1 */
    int landmark;               /* the cycle is landmark-registered (else linear in time) */
} dyn_trial_input;

/* One (trial, model) result.  Arrays NULL when the step making them was not reached. */
typedef struct dyn_trial_result {
    int failed;
    char reason[512];
    dyn_model_arm_param arm;          /* the arm as built */
    int ball;                   /* the ball rode with the hand */
    long long ball_release;     /* its release frame, -1: none */
    char ball_note[160];        /* why there was no ball */
    char radii_source[120];
    size_t frames_null;         /* frames without results */
    char null_reason[300];
    double *net, *drive;        /* n x 13 */
    double *mq;                 /* 5 x n x 13: each muscle's Q on every coordinate */
    double *len, *vel, *force;  /* n x 5 */
    double check;               /* largest relative Lagrange/Newton-Euler difference */
    unsigned char spans[DYN_TRIAL_NM][DYN_MODEL_MAX_COORDS];
    double *cyc;                /* cycle_points x 28 (coordinate-major: net, drive, muscles), or NULL without events */
    double ev[4][DYN_TRIAL_NCYCCOL];
    double *loads, *power;      /* n x 36, n x 6 (src/dyn/loads.h) */
    double *cyc_load;           /* cycle_points x 36, or NULL */
    double ev_load[4][DYN_LOADS_NVAL];
    double peak[DYN_LOADS_NVAL][4]; /* max, its frame, min, its frame (frames as doubles; -1: none) */
    long long start_frame;      /* energies: FP100 or FC .. BR */
    const char *start_event;
    double energy[2][3];        /* shoulder, elbow: transfer, generation, absorption */
    double arm_slot;            /* at BR, degrees */
    size_t energy_skipped;
} dyn_trial_result;

/* Builds the arm of trial `in` for `model` into *m (and r->arm, r->spans, the ball and radii
 * notes; r zeroed first).  Returns 0, or -1 with r->failed and r->reason. */
int dyn_trial_arm(const dyn_trial_params *p, const dyn_trial_input *in, int model, dyn_trial_result *r, dyn_model *m);

/* Computes every frame, the cycle and the reductions of trial `in` for `model` into *r
 * (zeroed first).  Returns 0, or -1 with r->failed and r->reason (the trial's data, or
 * memory).  Free r with dyn_trial_result_free in either case. */
int dyn_trial_compute(const dyn_trial_params *p, const dyn_trial_input *in, int model, dyn_trial_result *r);

/* Both models of trial `in` at once: r[0] the Lagrangian model, r[1] the Newton-Euler one,
 * each the same to the bit as dyn_trial_compute's, with each engine's pass made once per frame
 * for the two (dyn_lagrange_inverse_pair, dyn_newton_inverse_pair: the arms differ only in the
 * ball, which no body hangs from); each model's loads and check are its own.  Returns 0, or -1
 * when either result failed (its failed and reason set; the other may be complete).  Free both
 * with dyn_trial_result_free in every case. */
int dyn_trial_compute_pair(const dyn_trial_params *p, const dyn_trial_input *in, dyn_trial_result r[2]);

/* Frees the arrays of r (not r); NULL is accepted. */
void dyn_trial_result_free(dyn_trial_result *r);

/* The value of series (coordinate c, kind k: 0 net, 1 drive, 2 + muscle) at frame i of a
 * computed result of n frames; NaN off a muscle's span. */
double dyn_trial_series(const dyn_trial_result *r, size_t n, size_t c, size_t k, size_t i);

/* The arm's lab is the heading frame: trunk translations and their rates become H' p (H is
 * constant), angles unchanged.  q, qd, qdd: one frame's 13 values each, changed in place. */
void dyn_trial_to_heading(const double H[9], double *q, double *qd, double *qdd);

/* The same for n frames (n x 13 each), and valid[i] cleared where frame i has a value that
 * is not finite: the inputs of the explorer's simulations, as dyn_trial_compute sees them. */
void dyn_trial_heading_frames(const double H[9], size_t n, double *q, double *qd, double *qdd, unsigned char *valid);

/* The GHJC path in the trunk frame and its rates (the ghjc_path option): the lab path
 * ghjc (n x 3, the kinematics' stored path) taken into T frame by frame (R_T from the
 * stored trunk angles q[3..5] and the unit throw direction dir, origin q[0..2]), then
 * differentiated as the kinematics differentiated the angles (spline: smoothing spline at
 * spline_cutoff_hz, else central differences).  Allocates *path, *vel, *acc (n x 3 each,
 * NaN where a frame lacks them) and sets mean[] to the path's mean over the frames that have
 * all three.  Returns 0, or -1 with why (and nothing allocated). */
int dyn_trial_ghjc_path(const double *ghjc, const double *q, size_t n, const double dir[3], double rate, int spline,
                        double spline_cutoff_hz, double **path, double **vel, double **acc, double mean[3], char *why,
                        size_t nwhy);

#endif
