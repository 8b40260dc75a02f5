/* explore.h - the explorer stages over a pitchlab database: forward simulation
 * of a stored trial (`pitchlab simulate`), calibration of muscle constants into a named
 * muscle_param_set (`pitchlab calibrate`), EMG-based muscle moments against the model's
 * (`pitchlab emg`) and what-if re-runs of a trial's inverse dynamics (`pitchlab whatif`).
 * MODEL.md sections 8 and 10; schema/006_explorer.sql documents what is stored.
 *
 * Every stage reads the trial as the dynamics stage builds it (compute_dyn_load_trial: the
 * Lagrange model's arm with the muscle set in force), works on copies, and stores its result
 * in one transaction only when it succeeded: a bad option, a diverging simulation, a fit that
 * does not converge or a missing channel stores nothing and returns a one-line error.  The
 * stored trial (kinematics, dynamics) never changes.
 *
 * Frames: a stage works on the frames [frame_from, frame_to); both 0 means the pitch cycle
 * FC .. MIR (inclusive) when the trial's events were found, else the whole trial.
 *
 * GSL's default error handler aborts: the program installs its own (main.c). */
#ifndef PITCHLAB_EXPLORE_H
#define PITCHLAB_EXPLORE_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"

#define EXPLORE_MAX_CHANGES 16
#define EXPLORE_MAX_SWITCHES 8
#define EXPLORE_NAME_MAX 64

/* ---- whatif ---------------------------------------------------------------------------- */

typedef struct explore_whatif_opts {
    long long trial_id;
    const char *const *changes; /* nchange change texts (sim/whatif.h's language), in order */
    size_t nchange;             /* 1 .. EXPLORE_MAX_CHANGES */
    const char *muscle_set;     /* NULL: model_param muscle_set */
    const char *save_name;      /* NULL: store nothing; else a new whatif_scenario name */
} explore_whatif_opts;

typedef struct explore_peak {
    char quantity[EXPLORE_NAME_MAX]; /* "<coord>_<component>", component net, drive or a muscle */
    double baseline, changed;        /* the signed value of largest magnitude (NaN: none) */
    size_t baseline_frame, changed_frame;
} explore_peak;

typedef struct explore_whatif_result {
    long long trial_id;
    int cycle_window;            /* 1: angle changes spread over the cycle window, 0: constant */
    double ramp_s;
    size_t frame_from, frame_to; /* peaks over these frames */
    size_t npeak;
    explore_peak *peaks;         /* every coordinate (13), then net, drive, each spanning muscle */
    long long scenario_id;       /* the stored whatif_scenario, 0 when not saved */
} explore_whatif_result;

/* Re-runs the trial's inverse dynamics (Lagrange) with the changes and returns baseline and
 * changed peaks.  Angle changes use the window of sim/whatif.h placed by whatif_ramp_s before
 * FC and after MIR (a trial without events: the constant window); body-mass and muscle
 * changes rebuild the arm.  PL_EUSAGE for a change that does not parse (the message names it
 * and the position) or a scenario name already stored, PL_EDATA for a change pushing a mass or
 * length out of range, PL_ENOTFOUND for an unknown trial.  *out (freed with
 * explore_whatif_free) is NULL on error.  Success does not promise a finite peak on every row
 * (NaN when no frame of the range has that moment). */
int explore_whatif(sqlite3 *db, const explore_whatif_opts *o, explore_whatif_result **out, pl_err *err)
    __attribute__((warn_unused_result));
void explore_whatif_free(explore_whatif_result *r);

/* ---- simulate ---------------------------------------------------------------------------- */

typedef struct explore_sim_opts {
    long long trial_id;
    const char *free_coords;    /* comma-separated coordinate names (required) */
    const char *locked_coords;  /* comma-separated, or NULL: every other one is prescribed */
    double load_mass_kg;        /* hand-held point mass at the hand's end, >= 0 (0: none) */
    const char *const *switches;/* nswitch texts "COORD>VALUE[deg|rad]:MUSCLE.PROP OP VALUE[unit]" */
    size_t nswitch;             /* <= EXPLORE_MAX_SWITCHES */
    double rtol, atol;          /* ODE local error targets; NaN: model_param sim_rtol, sim_atol */
    const char *stepper;        /* rk8pd (NULL), rkf45, rkck, msadams */
    size_t max_steps;           /* driver steps per frame, 0: 100000 */
    const char *muscle_set;     /* NULL: model_param muscle_set */
    const char *initial_q;      /* "COORD=VALUE[deg|rad|m],...": initial values given instead of
                                   the first frame's (NULL: none) */
    const char *initial_qdot;   /* "COORD=VALUE[dps|rad/s|m/s],...", likewise for velocities */
    size_t frame_from, frame_to;
    int store;                  /* != 0: store the run (simulation, simulation_coord) */
} explore_sim_opts;

typedef struct explore_sim_coord {
    char name[EXPLORE_NAME_MAX];
    double pearson_r, rms;      /* rad (m for translations) */
    double *simulated, *simulated_rate, *measured; /* frames values each (rate: rad/s or m/s) */
} explore_sim_coord;

typedef struct explore_sim_result {
    long long trial_id;
    size_t frame_from, frame_to, frames;
    double *time;               /* frames values, s from the trial's start */
    size_t ncoord;              /* free coordinates */
    explore_sim_coord coord[13];
    size_t nswitch;             /* the options' switches, then the muscle set's */
    double switch_time[EXPLORE_MAX_SWITCHES]; /* s; NaN for a switch that never fired */
    long long simulation_id;    /* 0 when not stored */
} explore_sim_result;

/* Simulates the trial forward from its first frame (in range: q and qd of the kinematics
 * there) with the free coordinates integrated, locked ones held, the rest prescribed.  A
 * muscle set with phase-switched laws (a calibration with switches) adds its switches after
 * the options' own.  PL_EUSAGE for an unknown or repeated
 * coordinate, one both free and locked, a negative mass, bad tolerances or switch text;
 * PL_EDATA for a range with a frame lacking kinematics or a simulation that diverges (step
 * size underflow, the step limit, a speed above sim_max_speed_rad_s): nothing is stored.
 * *out (explore_sim_free) is NULL on error.  Success does not promise that the simulated
 * motion resembles the measured one: that is what r and RMS report. */
int explore_simulate(sqlite3 *db, const explore_sim_opts *o, explore_sim_result **out, pl_err *err)
    __attribute__((warn_unused_result));
void explore_sim_free(explore_sim_result *r);

/* ---- calibrate ----------------------------------------------------------------------------- */

typedef struct explore_cal_opts {
    long long trial_id;
    const char *name;           /* the new muscle_param_set's name (required, not yet stored) */
    const char *muscles;        /* comma-separated; NULL: "biceps,triceps" */
    const char *fields;         /* comma-separated of k1, k2, mu; NULL: "k1,mu" (K1 and K2 share
                                   a rest length by default, so only their sum is identifiable) */
    int target_emg;             /* 0: measured motion through simulate; 1: EMG-based moments */
    const char *const *switches;/* nswitch phase switches (simulate's syntax): the switched
                                   laws of the fitted muscles are fitted too */
    size_t nswitch;             /* <= EXPLORE_MAX_SWITCHES */
    /* motion: */
    const char *free_coords;    /* NULL: "elbow_flexion" */
    double rtol, atol;          /* NaN: model_param */
    /* emg: */
    const char *map;            /* "muscle=CHANNEL,..." or NULL: model_param emg_channel_* */
    long long mvc_trial_id;     /* 0: the trial itself */
    size_t window;              /* 0: model_param emg_rms_window */
    double bound_factor;        /* bounds initial / f .. initial x f; 0: 100 */
    size_t max_iter;            /* 0: 100 */
    const char *muscle_set;     /* the starting constants; NULL: model_param muscle_set */
    size_t frame_from, frame_to;
} explore_cal_opts;

typedef struct explore_cal_result {
    long long set_id;
    size_t nparam;
    char param[16][EXPLORE_NAME_MAX]; /* "biceps.k1", "biceps.mu@1" (the law of switch 1) ... */
    double initial[16], value[16], se[16];
    int at_bound[16];
    double rms, initial_cost, cost;
    size_t iterations, nresid;
} explore_cal_result;

/* Fits the constants and stores them as muscle_param_set `name` (source 'calibrated', units
 * SI) with standard errors, residuals and the data used; a switch's fitted law is stored as
 * its muscle's phase s row with the switch's text.  PL_EUSAGE for bad options or a
 * name already stored, PL_EDATA when the fit does not converge or its simulation fails:
 * nothing stored.  *out is caller-owned (free()).  Success does not promise identifiable or
 * physiological constants: a value the bound decided is flagged at_bound, and a large
 * standard error says the data hardly constrain it. */
int explore_calibrate(sqlite3 *db, const explore_cal_opts *o, explore_cal_result **out, pl_err *err)
    __attribute__((warn_unused_result));

/* ---- emg ------------------------------------------------------------------------------------ */

typedef struct explore_emg_opts {
    long long trial_id;
    const char *map;            /* "muscle=CHANNEL,..." or NULL: model_param emg_channel_* */
    long long mvc_trial_id;     /* 0: the trial itself */
    size_t window;              /* 0: model_param emg_rms_window */
    double gain;                /* NaN: model_param emg_marras_gain_n_per_cm2 */
    const char *muscle_set;
    size_t frame_from, frame_to;
    int store;
} explore_emg_opts;

typedef struct explore_emg_muscle {
    char muscle[EXPLORE_NAME_MAX], channel[EXPLORE_NAME_MAX], coord[EXPLORE_NAME_MAX];
    double mvc_max, pearson_r;  /* r NaN when degenerate */
    size_t npair;
    double *emg_moment, *model_moment; /* frames values (N m) */
} explore_emg_muscle;

typedef struct explore_emg_result {
    long long trial_id;
    size_t frame_from, frame_to, frames, window;
    double gain;
    size_t nmuscle;
    explore_emg_muscle m[5];
} explore_emg_result;

/* The EMG chain of sim/emg.h on each mapped channel (C3D values are already volts), the
 * Marras moment on the muscle's main coordinate and Pearson r against the model's muscle
 * moment there.  PL_ENOTFOUND for an unknown trial or channel, PL_EUSAGE for a bad map or a
 * window longer than the trial, PL_EDATA for an MVC trial without signal.  *out
 * (explore_emg_free) is NULL on error.  Success does not promise a finite r (NaN when a series
 * is constant or fewer than 2 frames pair up). */
int explore_emg(sqlite3 *db, const explore_emg_opts *o, explore_emg_result **out, pl_err *err)
    __attribute__((warn_unused_result));
void explore_emg_free(explore_emg_result *r);

/* The frame range of a "A:B" text (B exclusive, A < B), for the commands' --frames. */
int explore_parse_frames(const char *text, size_t *from, size_t *to, pl_err *err)
    __attribute__((warn_unused_result));

#endif
