/* emg.h - `pitchlab emg`: EMG-based muscle moments against the model's (MODEL.md 8).
 * The stage's contract; explore.h says what every explorer stage shares. */
#ifndef PITCHLAB_EXPLORE_EMG_H
#define PITCHLAB_EXPLORE_EMG_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "explore/explore.h"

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
    double *sim_emg_moment, *model_moment; /* frames values (N m) */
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

#endif
