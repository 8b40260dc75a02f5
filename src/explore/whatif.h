/* whatif.h - `pitchlab whatif`: a stored trial's inverse dynamics re-run with changes (MODEL.md 10).
 * The stage's contract; explore.h says what every explorer stage shares. */
#ifndef PITCHLAB_EXPLORE_WHATIF_H
#define PITCHLAB_EXPLORE_WHATIF_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "explore/explore.h"

typedef struct explore_whatif_opts {
    long long trial_id;
    const char *const *changes; /* nchange change texts (sim/whatif.h's language), in order */
    size_t nchange;             /* 1 .. EXPLORE_MAX_CHANGES */
    const char *muscle_set;     /* NULL: model_param muscle_set */
    const char *save_name;      /* NULL: store nothing; else a new whatif_scenario name */
} explore_whatif_opts;

typedef struct explore_whatif_peak {
    char quantity[EXPLORE_NAME_MAX]; /* "<coord>_<component>", component net, drive or a muscle */
    double baseline, changed;        /* the signed value of largest magnitude (NaN: none) */
    size_t baseline_frame, changed_frame;
} explore_whatif_peak;

typedef struct explore_whatif_result {
    long long trial_id;
    int cycle_window;            /* 1: angle changes spread over the cycle window, 0: constant */
    double ramp_s;
    size_t frame_from, frame_to; /* peaks over these frames */
    size_t npeak;
    explore_whatif_peak *peaks;         /* every coordinate (13), then net, drive, each spanning muscle */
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

#endif
