/* compute_kin.h - the kinematics stage of `pitchlab compute`: imported markers -> joint
 * angles, velocities, accelerations, segment angular velocities, pitch events and pitch-cycle
 * curves, stored in trial_kinematics, trial_event and cycle (MODEL.md sections 1-3,
 * 6 and 7; schema/003_kinematics.sql documents every column).
 *
 * ARCHITECTURE.md "src/kin": the stage reads one trial's rows into arrays, calls the leaf
 * kin_trial_compute (src/kin/trial.h: the whole per-trial computation) and writes the
 * results in one transaction per trial, so a trial's kinematics are stored whole or not at
 * all.  Worker threads compute; the calling thread alone reads and writes the database, and a
 * read error (not the end of the rows) stops the stage with its message.
 *
 * Per trial: the session's marker map (else the import-time model names of the built-in
 * map), the left-handed mirror (lab Y -> -Y and L/R names swapped), gap filling up to
 * max_gap frames, the zero-lag Butterworth, segment frames and joint centres, the GHJC
 * (functional from the session's rom/model/static trial, fitted once per session, else the
 * offset fallback; the method is stored), the Cardan angles with clinical signs, unwrapped,
 * their derivatives (central or smoothing spline), the segment angular velocities, the
 * segment lengths L1..L8, the trial-mean GHJC, RSAC, CLAV and RSAA in the trunk frame that the
 * dynamics need (016_kin_landmarks.sql), and for pitching trials the four events and the
 * pitch cycle.  A
 * trial that cannot be computed (a required marker missing, a marker jumping further than
 * marker_jump_max_m between frames, no frame with usable markers) is stored as status
 * 'failed' with its reason and nothing else; a pitching trial whose events cannot all be
 * found keeps its full-rate kinematics, is marked events_status 'missing' with the reason
 * and gets no trial_event or cycle rows.  A trial whose input_hash (its content, the session's
 * GHJC trials, the marker map, hand, throw direction, parameter set and code version) is
 * unchanged is skipped unless forced. */
#ifndef PITCHLAB_COMPUTE_KIN_H
#define PITCHLAB_COMPUTE_KIN_H
#include <sqlite3.h>
#include <stddef.h>
#include <stdio.h>

#include "base/err.h"
#include "base/shard.h"

typedef struct compute_kin_options {
    long long trial_id;  /* compute only this trial (> 0), or every trial (0) */
    int force;           /* recompute even when the input hash is unchanged */
    int jobs;            /* worker threads; 0 = one per core */
    FILE *msg;           /* per-trial problems are reported here (may be NULL) */
    int progress;        /* draw a progress bar on msg when it is a terminal */
    shard_spec shard;    /* only the trials of this partition (shard.h); n = 0: all */
} compute_kin_options;

typedef struct compute_kin_stats {
    size_t trials;       /* trials considered */
    size_t computed;     /* computed and stored with status 'ok' */
    size_t unchanged;    /* skipped: same input hash */
    size_t failed;       /* stored with status 'failed' (each reported on msg) */
    size_t no_events;    /* of computed: pitching trials whose events were not all found */
    size_t frames;       /* point frames of the computed trials */
} compute_kin_stats;

/* Computes the kinematics of every trial (or of o->trial_id) whose inputs changed since
 * they were last computed.  Returns PL_OK when every trial computed (events missing for
 * some is not a failure; see st->no_events), PL_EPARTIAL when some trials failed (each
 * stored with its reason and reported on o->msg), PL_ENOTFOUND when o->trial_id does not
 * exist, PL_EDATA for a parameter set the leaves refuse (e.g. an odd filter_order), another
 * code when the batch could not run.  *st is always written. */
int compute_kin(sqlite3 *db, const compute_kin_options *o, compute_kin_stats *st, pl_err *err)
    __attribute__((warn_unused_result));

/* Writes the per-frame CSV of `pitchlab export --trial ID --csv` to out: frame, time_s,
 * trunk_x_m, trunk_y_m, trunk_z_m, and <name>_deg, <name>_vel_dps for the ten angles
 * (trunk_tilt ... wrist_pronation), empty cells for NULL values.  PL_ENOTFOUND when the
 * trial has no stored kinematics, PL_EDATA when its computation failed (err says why). */
int compute_kin_export_csv(sqlite3 *db, long long trial_id, FILE *out, pl_err *err)
    __attribute__((warn_unused_result));

#endif
