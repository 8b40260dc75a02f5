/* simulate.h - `pitchlab simulate`: forward simulation of a stored trial (MODEL.md 8).
 * The stage's contract; explore.h says what every explorer stage shares. */
#ifndef PITCHLAB_EXPLORE_SIMULATE_H
#define PITCHLAB_EXPLORE_SIMULATE_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "explore/explore.h"

typedef struct explore_simulate_opts {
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
} explore_simulate_opts;

typedef struct explore_simulate_coord {
    char name[EXPLORE_NAME_MAX];
    double pearson_r, rms;      /* rad (m for translations) */
    double *simulated, *simulated_rate, *measured; /* frames values each (rate: rad/s or m/s) */
} explore_simulate_coord;

typedef struct explore_simulate_result {
    long long trial_id;
    size_t frame_from, frame_to, frames;
    double *time;               /* frames values, s from the trial's start */
    size_t ncoord;              /* free coordinates */
    explore_simulate_coord coord[13];
    size_t nswitch;             /* the options' switches, then the muscle set's */
    double switch_time[EXPLORE_MAX_SWITCHES]; /* s; NaN for a switch that never fired */
    long long simulation_id;    /* 0 when not stored */
} explore_simulate_result;

/* Simulates the trial forward from its first frame (in range: q and qd of the kinematics
 * there) with the free coordinates integrated, locked ones held, the rest prescribed.  A
 * muscle set with phase-switched laws (a calibration with switches) adds its switches after
 * the options' own.  PL_EUSAGE for an unknown or repeated
 * coordinate, one both free and locked, a negative mass, bad tolerances or switch text;
 * PL_EDATA for a range with a frame lacking kinematics or a simulation that diverges (step
 * size underflow, the step limit, a speed above sim_max_speed_rad_s): nothing is stored.
 * *out (explore_simulate_free) is NULL on error.  Success does not promise that the simulated
 * motion resembles the measured one: that is what r and RMS report. */
int explore_simulate(sqlite3 *db, const explore_simulate_opts *o, explore_simulate_result **out, pl_err *err)
    __attribute__((warn_unused_result));
void explore_simulate_free(explore_simulate_result *r);

#endif
