/* compute_dyn.h - the dynamics stage of `pitchlab compute`: stored kinematics -> full-rate
 * joint moments of the Lagrangian and/or Newton-Euler model, the five muscle elements, their
 * pitch-cycle curves and at-event values, stored in trial_dynamics, cycle_moment and
 * event_moment (MODEL.md sections 3-5 and 7; schema/005_dynamics.sql documents
 * every column, sql/moments.sql the peaks view), and the joint loads and powers of MODEL.md
 * 4b (src/dyn/loads.h) from each frame's Newton-Euler pass, stored at full rate and in
 * cycle_load, event_load, load_peak and trial_load (schema/007_loads.sql).
 *
 * ARCHITECTURE.md "src/dyn": the stage reads one trial's kinematics (trial_kinematics with
 * the trial-mean GHJC and landmarks the kinematics stored, 016_kin_landmarks.sql;
 * trial_event), the pitcher's anthropometrics and model_param (no marker), hands them to the
 * leaf dyn_trial_compute (src/dyn/trial.h) once per model and writes the results of all the
 * trial's models in one transaction, so a trial's moments are stored whole or not at all.
 *
 * Per trial and model: the body mass (the pitcher's latest anthropometrics row with a
 * mass; none fails every trial of that pitcher with a reason saying so), segment masses from
 * the selected table, the kinematics' L1..L8 (measured elbow and wrist widths win for the
 * radii), the trial-mean GHJC in the trunk frame (the kinematics' stored mean; with
 * model_param ghjc_path = 1 the stored GHJC path itself, MODEL.md 4's measured-GHJC option),
 * the muscle origins from the kinematics' trial-mean RSAC, CLAV and RSAA in the trunk frame,
 * the muscle laws of MODEL.md 5 with rest lengths scaled by L4, the ball (MODEL.md 4: per
 * model switch, at the hand's end until ball release; only pitching trials whose events were
 * found carry it).  Kinematics stored without the landmarks (before 016) fail the trial,
 * asking for a recompute.
 * Every frame runs both engines on the same bodies; the model's own engine gives `net`, the
 * other checks it (trial_dynamics.check_max_rel_diff).  Frames without kinematics give NaN
 * outputs, counted with a reason.  A trial whose input_hash is unchanged is skipped unless
 * forced.  Worker threads compute and encode the trials (a few per thread in flight); only
 * the calling thread touches SQLite, and results are written in trial order. */
#ifndef PITCHLAB_COMPUTE_DYN_H
#define PITCHLAB_COMPUTE_DYN_H
#include <sqlite3.h>
#include <stddef.h>
#include <stdio.h>

#include "dyn/model.h"
#include "base/err.h"
#include "base/shard.h"

/* Models, as bits of compute_dyn_options.models. */
enum { COMPUTE_DYN_LAGRANGE = 1, COMPUTE_DYN_NEWTON = 2 };

typedef struct compute_dyn_options {
    int models;          /* COMPUTE_DYN_LAGRANGE and/or COMPUTE_DYN_NEWTON; 0 = lagrange */
    long long trial_id;  /* compute only this trial (> 0), or every trial with kinematics (0) */
    int force;           /* recompute even when the input hash is unchanged */
    int jobs;            /* worker threads; 0 = one per core (at most 64) */
    FILE *msg;           /* per-trial problems are reported here (may be NULL) */
    int progress;        /* draw a progress bar on msg when it is a terminal */
    shard_spec shard;    /* only the trials of this partition (shard.h); n = 0: all */
} compute_dyn_options;

typedef struct compute_dyn_stats {
    size_t trials;         /* (trial, model) pairs considered */
    size_t computed;       /* computed and stored with status 'ok' */
    size_t unchanged;      /* skipped: same input hash */
    size_t failed;         /* stored with status 'failed' (each reported on msg) */
    size_t no_cycle;       /* of computed: no pitch cycle (not a pitch, or events missing) */
    size_t frames;         /* frames of the computed pairs */
    size_t frames_null;    /* of those, frames without moments */
    size_t check_flagged;  /* computed pairs whose engine check exceeded dyn_check_tolerance */
    double check_max_rel_diff; /* the largest check difference of this run (0 if none) */
} compute_dyn_stats;

/* Computes the moments of every trial with kinematics of status 'ok' (or of o->trial_id)
 * for the requested models, skipping pairs whose inputs did not change.  Returns PL_OK when
 * every pair computed (no cycle is not a failure), PL_EPARTIAL when some failed (each stored
 * with its reason and reported on o->msg), PL_ENOTFOUND when o->trial_id has no stored
 * kinematics, PL_EDATA for parameters the stage refuses (a missing or absurd model_param, an
 * unknown segment_table, ghjc_path = 1 on a database whose kinematics have no GHJC path
 * column), PL_EUSAGE for unknown model bits or negative jobs, another code when the batch
 * could not run.  *st is always written.  Success does not promise moments on every frame
 * (st->frames_null) nor a pitch cycle (st->no_cycle). */
int compute_dyn_run(sqlite3 *db, const compute_dyn_options *o, compute_dyn_stats *st, pl_err *err)
    __attribute__((warn_unused_result));

/* The per-frame moment columns of the export for one trial and model.  names[c] is the c-th
 * column's name: for each angle of the kinematics export (trunk_tilt ... wrist_pronation,
 * 10) `<coord>_net_nm`, then each `<coord>_drive_nm`, then `<coord>_<muscle>_nm` for each
 * angle and muscle (biceps, triceps, deltoid, pectoralis_major, infraspinatus), then
 * trunk_x_net_n, trunk_y_net_n, trunk_z_net_n (heading-frame axes), then `<muscle>_length_m`,
 * `<muscle>_velocity_mps`, `<muscle>_force_n` for each muscle, then the 36 joint-load
 * components of schema/007_loads.sql (`<joint>_force_x_n` .. `<joint>_prox_moment_z_nm` for
 * shoulder, elbow, wrist) and the field's five names for some of them (elbow_varus_moment_nm =
 * elbow_moment_x_nm, elbow_compressive_force_n = elbow_force_z_n, shoulder_compressive_force_n
 * = shoulder_force_z_n, shoulder_anterior_force_n = shoulder_force_x_n,
 * shoulder_internal_rotation_moment_nm = shoulder_moment_z_nm; empty for dynamics stored
 * before the loads existed).  values is nframes x ncol,
 * row-major; NaN marks an empty cell (a frame without moments, or a muscle that does not span
 * the coordinate).  The struct and everything it points to are owned by the caller, who frees
 * them with compute_dyn_columns_free. */
typedef struct compute_dyn_columns {
    size_t ncol, nframes;
    const char *const *names;  /* ncol names */
    double *values;            /* nframes x ncol */
} compute_dyn_columns;

/* Fills *out for trial_id and model ("lagrange" or "newton").  PL_ENOTFOUND when that pair
 * has no stored dynamics, PL_EDATA when its computation failed (err holds the reason) or its
 * BLOBs are damaged, PL_EUSAGE for another model name.  *out is NULL on error. */
int compute_dyn_export_columns(sqlite3 *db, long long trial_id, const char *model,
                               compute_dyn_columns **out, pl_err *err)
    __attribute__((warn_unused_result));

/* Frees what compute_dyn_export_columns returned; accepts NULL. */
void compute_dyn_columns_free(compute_dyn_columns *c);

/* One trial as the dynamics stage sees it, for the explorer (explore.h): the arm it builds
 * and the kinematics it feeds the engines. */
typedef struct compute_dyn_trial {
    long long trial_id;
    size_t nframes;
    double rate;               /* point rate, Hz */
    dyn_model_arm_param arm;         /* masses, L1..L8, GHJC, ball, muscle laws and attachments */
    dyn_model model;           /* dyn_model_arm_build(&arm); the ball's mass is on from frame 0 */
    long long ball_release;    /* frame from which the ball's mass is 0 (as compute does), or -1 */
    double *q, *qd, *qdd;      /* nframes x 13, coordinates 0-2 in the heading frame (the arm's lab) */
    unsigned char *valid;      /* nframes: 1 where q, qd, qdd are all finite and valid */
    int have_events;           /* FC, MER, BR, MIR all found */
    size_t ev_frame[4];        /* their frames when have_events */
    char muscle_set[64];       /* the muscle_param_set applied ("default": model_param) */
    char param_hash[33];       /* db_param_set_hash at loading */
} compute_dyn_trial;

/* Loads trial_id's kinematics, events and arm exactly as compute_dyn_run builds them for
 * `model` ("lagrange" or "newton"), with the muscle constants of muscle_param_set
 * `muscle_set` (NULL: model_param muscle_set).  *out is the caller's, freed with
 * compute_dyn_trial_free.  PL_ENOTFOUND when the trial has no kinematics with status ok,
 * PL_EDATA when its data give no arm (no body mass, missing markers, ...) or the set does not
 * exist or is not in SI units, PL_EUNSUPPORTED under ghjc_path = 1, PL_EUSAGE for a bad model
 * name or id.  *out is NULL on error. */
int compute_dyn_load_trial(sqlite3 *db, long long trial_id, const char *model, const char *muscle_set,
                           compute_dyn_trial **out, pl_err *err) __attribute__((warn_unused_result));

/* Frees what compute_dyn_load_trial returned; accepts NULL. */
void compute_dyn_trial_free(compute_dyn_trial *t);

#endif
