/* export.h - the export stage of `pitchlab export`: stored trials out as long-format CSV
 * (one row per trial x frame, or per trial x pitch-cycle point), OpenSim marker files
 * (.trc), joint angles (.mot) and net moments (.sto, the layout of OpenSim's Inverse
 * Dynamics output).
 *
 * The signal columns are not listed here: the per-frame columns are those of the
 * kinematics export (compute_kin_export_csv) followed by those of the dynamics export
 * (compute_dyn_export_columns), and the cycle columns are every column of the `cycle`,
 * `cycle_moment` and `cycle_load` rows (sql/queries/export_cycle*.sql; the loads also under the
 * field's five names of the full-rate export), so a column a later stage adds to
 * those flows through without a change here.  README.md ("Export formats") documents the
 * columns and the OpenSim conventions. */
#ifndef PITCHLAB_EXPORT_H
#define PITCHLAB_EXPORT_H
#include <sqlite3.h>
#include <stddef.h>
#include <stdio.h>

#include "base/err.h"

typedef struct export_options {
    const long long *trials; /* the trials, in output order */
    size_t n_trials;
    const char *model;       /* "lagrange" or "newton"; NULL: lagrange when stored */
    int cycle;               /* CSV: the 101-point curves instead of the full-rate frames */
    int all_columns;         /* CSV: keep columns that are empty for every row */
    FILE *msg;               /* trials skipped in a batch are reported here (may be NULL) */
} export_options;

/* Writes the long-format CSV of o->trials to out.  Columns: trial_id, pitcher, pitch_type,
 * throws, then frame, time_s, pct_cycle, event (the events on the frame, "+"-joined),
 * fc_frame, mer_frame, br_frame, mir_frame, <event>_frame for every other event of
 * trial_event, and the signal columns (full rate), or point, pct, mer_pct, br_pct,
 * <event>_pct and the cycle columns (o->cycle); columns empty in every row are left out
 * unless o->all_columns (trial_id and frame / point always stay).  With one trial, a trial that cannot be exported is an error
 * (PL_ENOTFOUND without kinematics, PL_EDATA when they failed or, for o->cycle, when it has
 * no pitch cycle; an o->model not stored is PL_ENOTFOUND); with several, it is reported on
 * o->msg, left out, and the call returns PL_EPARTIAL after writing the others. */
int export_csv(sqlite3 *db, const export_options *o, FILE *out, pl_err *err) __attribute__((warn_unused_result));

/* Writes trial_id's markers as an OpenSim TRC file (mm, the lab frame as imported, each
 * marker under its label without the "Subject:" prefix; missing samples as empty fields).
 * name goes on line 1.  PL_ENOTFOUND for an unknown trial or one without markers. */
int export_trc(sqlite3 *db, long long trial_id, const char *name, FILE *out, pl_err *err)
    __attribute__((warn_unused_result));

/* Writes trial_id's joint coordinates as an OpenSim motion file (.mot, inDegrees=yes):
 * time, trunk_tx, trunk_ty, trunk_tz (m), then the ten angles (deg) under their MODEL.md 3
 * names.  Errors as export_csv for one trial. */
int export_mot(sqlite3 *db, long long trial_id, FILE *out, pl_err *err) __attribute__((warn_unused_result));

/* Writes trial_id's net generalized forces under model (NULL: lagrange) in the layout of
 * OpenSim's Inverse Dynamics output (.sto, inDegrees=no): time, then `<coordinate>_force`
 * (N) for the trunk translations and `<coordinate>_moment` (N m) for each angle.
 * PL_ENOTFOUND when the trial has no stored dynamics of that model. */
int export_sto(sqlite3 *db, long long trial_id, const char *model, FILE *out, pl_err *err)
    __attribute__((warn_unused_result));

/* Fills *ids (malloc'd, caller frees) with the distinct trial_id values of view (a view or
 * table of identifier characters), in order.  PL_ENOTFOUND when it does not exist,
 * PL_EDATA when it has no trial_id column or no trials. */
int export_view_trials(sqlite3 *db, const char *view, long long **ids, size_t *n, pl_err *err)
    __attribute__((warn_unused_result));

#endif
