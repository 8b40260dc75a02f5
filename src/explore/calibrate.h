/* calibrate.h - `pitchlab calibrate`: muscle constants fitted to a trial, stored as a muscle set (MODEL.md 8).
 * The stage's contract; explore.h says what every explorer stage shares. */
#ifndef PITCHLAB_EXPLORE_CALIBRATE_H
#define PITCHLAB_EXPLORE_CALIBRATE_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "explore/explore.h"

typedef struct explore_calibrate_opts {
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
} explore_calibrate_opts;

typedef struct explore_calibrate_result {
    long long set_id;
    size_t nparam;
    char param[16][EXPLORE_NAME_MAX]; /* "biceps.k1", "biceps.mu@1" (the law of switch 1) ... */
    double initial[16], value[16], se[16];
    int at_bound[16];
    double rms, initial_cost, cost;
    size_t iterations, nresid;
} explore_calibrate_result;

/* Fits the constants and stores them as muscle_param_set `name` (source 'calibrated', units
 * SI) with standard errors, residuals and the data used; a switch's fitted law is stored as
 * its muscle's phase s row with the switch's text.  PL_EUSAGE for bad options or a
 * name already stored, PL_EDATA when the fit does not converge or its simulation fails:
 * nothing stored.  *out is caller-owned (free()).  Success does not promise identifiable or
 * physiological constants: a value the bound decided is flagged at_bound, and a large
 * standard error says the data hardly constrain it. */
int explore_calibrate(sqlite3 *db, const explore_calibrate_opts *o, explore_calibrate_result **out, pl_err *err)
    __attribute__((warn_unused_result));

#endif
