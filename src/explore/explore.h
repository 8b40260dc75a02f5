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

/* The frame range of a "A:B" text (B exclusive, A < B), for the commands' --frames. */
int explore_parse_frames(const char *text, size_t *from, size_t *to, pl_err *err)
    __attribute__((warn_unused_result));

/* The four stages, one header (and one .c) each; each includes this header first. */
#include "explore/calibrate.h"
#include "explore/emg.h"
#include "explore/simulate.h"
#include "explore/whatif.h"

#endif
