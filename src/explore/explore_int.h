/* explore_int.h - what the explorer stage files share (explore.c), and the parts of
 * simulate.c and emg.c that calibrate.c runs too.  Not a public header: callers use
 * explore.h. */
#ifndef PITCHLAB_EXPLORE_INT_H
#define PITCHLAB_EXPLORE_INT_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "base/stage.h"
#include "compute/compute_dyn.h"
#include "dyn/lagrange.h"
#include "dyn/model.h"
#include "explore/explore.h"
#include "sim/simulate.h"
#include "sim/whatif.h"

#define NQ DYN_MODEL_ARM_NCOORD
#define NM DYN_MODEL_ARM_NMUSCLE

/* The muscles by their dyn_arm index, and the coordinate each muscle's EMG moment is
 * compared on: its main action in the arm. */
extern const char *const explore_muscle_names[NM];
extern const size_t explore_muscle_coord[NM];

/* compute_dyn_trial's event frames: foot contact, maximum internal rotation. */
enum { EV_FC = 0, EV_MIR = 3 };

/* ---- explore.c ---------------------------------------------------------------------------- */

/* The explorer's statements (sql/queries/explore_*.sql), the indices of a stage run's table. */
enum {
    EXPLORE_Q_ANALOG,           /* one analog channel of a trial, with the rates */
    EXPLORE_Q_SET_SWITCHES,     /* the phase-switched laws of a muscle set */
    EXPLORE_Q_INSERT_SCENARIO,
    EXPLORE_Q_INSERT_PEAK,
    EXPLORE_Q_INSERT_SIM,
    EXPLORE_Q_INSERT_SIM_COORD,
    EXPLORE_Q_INSERT_EMG,
    EXPLORE_Q_INSERT_SET,
    EXPLORE_Q_INSERT_SET_VALUE,
    EXPLORE_Q_N
};
#define EXPLORE_Q(k) (1u << (k))

/* Prepares the statements a stage run needs, those whose EXPLORE_Q bit is set in `which`,
 * into a table indexed by the enum (the others stay empty); stage_sql_open's errors. */
int explore_sql_open(sqlite3 *db, unsigned which, stage_sql **q, pl_err *err);

/* Binds n doubles (stride apart) to parameter `name` as a stored series (base/blob.h, the
 * derived series' codec and precision: migration 020); SQLITE_NOMEM when out of memory. */
int explore_bind_blob(sqlite3_stmt *st, const char *name, const double *v, size_t n, size_t stride);

/* Is there a row for one-parameter query sql with ?1 = text (or id when text is NULL)? */
int explore_row_exists(sqlite3 *db, const char *sql, const char *text, long long id);

/* The index of the coordinate (sim_whatif_coord_name) or muscle named by the len bytes at name:
 * 1 and *k, or 0 when there is none. */
int explore_coord_index(const char *name, size_t len, size_t *k);
int explore_muscle_index(const char *name, size_t len, size_t *k);

/* A comma-separated list of coordinate names (NULL: none) into mask (NQ entries, zeroed
 * first), of muscle names into mask (NM); PL_EUSAGE naming an unknown or repeated name
 * (`what` names the option). */
int explore_parse_coords(const char *text, const char *what, unsigned char mask[NQ], size_t *count, pl_err *err);
int explore_parse_muscles(const char *text, unsigned char mask[NM], size_t *count, pl_err *err);

/* Loads the trial as the dynamics stage builds it (Lagrange model, muscle set `set`, NULL:
 * model_param's): PL_ENOTFOUND naming a trial that does not exist, PL_EDATA for one without
 * a point rate.  *ct (compute_dyn_trial_free) is NULL on error. */
int explore_load_trial(sqlite3 *db, long long id, const char *set, compute_dyn_trial **ct, pl_err *err);

/* The frame range [*i0, *i1) of the options (both 0: the default of explore.h); PL_EUSAGE
 * for one outside the trial.  explore_range_valid: PL_EDATA naming the first frame of the
 * range without kinematics. */
int explore_frame_range(const compute_dyn_trial *ct, size_t from, size_t to, size_t *i0, size_t *i1, pl_err *err);
int explore_range_valid(const compute_dyn_trial *ct, size_t i0, size_t i1, pl_err *err);

/* Inverse dynamics of frames [i0, i1) into out[i - i0], the ball's mass dropped at ball
 * release as compute does; frames without kinematics or refused by the engine are NaN. */
void explore_run_inverse(const dyn_model *m0, long long ball_release, const double *q, const double *qd,
                         const double *qdd, const unsigned char *valid, size_t i0, size_t i1,
                         dyn_lagrange_result *out);

/* ---- simulate.c --------------------------------------------------------------------------- */

/* One parsed --switch. */
typedef struct explore_switch {
    size_t coord;
    int rising;
    double threshold;
    sim_whatif_change change;
} explore_switch;

/* The simulation setup shared by simulate and calibrate --target motion. */
typedef struct explore_sim_setup {
    unsigned char free_mask[NQ], locked_mask[NQ];
    size_t nfree, nlocked;
    sim_simulate_switch sw[EXPLORE_MAX_SWITCHES];
    sim_simulate_config cfg;
} explore_sim_setup;

/* "COORD>VALUE[deg|rad]:MUSCLE.PROP OP VALUE[unit]" (or "<" for a falling threshold);
 * PL_EUSAGE saying what is wrong. */
int explore_parse_switch(const char *text, explore_switch *s, pl_err *err);

/* Tolerances of the options, or model_param's where they are NaN, checked. */
int explore_tolerances(const stage_params *pp, double rtol, double atol, double *r, double *a, pl_err *err);

/* Options of simulate (and calibrate's motion target) that need no trial, into s and ps. */
int explore_simulate_options(const char *free_coords, const char *locked_coords, double load_kg,
                        const char *const *switches, size_t nswitch, explore_sim_setup *s, explore_switch *ps,
                        pl_err *err);

/* The switches' laws on the trial's arm and the ODE settings, into s. */
int explore_setup_sim(const stage_params *pp, const compute_dyn_trial *ct, const explore_switch *ps, size_t nswitch,
                      double load_kg, double rtol, double atol, int stepper, size_t max_steps, explore_sim_setup *s,
                      pl_err *err);

/* ---- emg.c -------------------------------------------------------------------------------- */

/* EMG-based and model muscle moments over frames [i0, i1) for the mapped muscles. */
typedef struct explore_emg_work {
    size_t nmuscle;
    size_t muscle[NM];
    char channel[NM][EXPLORE_NAME_MAX];
    double mvc_max[NM];
    double *emg_q[NM], *model_q[NM];  /* (i1 - i0) values each */
} explore_emg_work;

/* Window and gain of the options, or model_param's where they are 0 / NaN, checked. */
int explore_emg_settings(const stage_params *pp, size_t window_opt, double gain_opt, size_t *window, double *gain,
                         pl_err *err);

/* Fills w for the muscles of `map` (NULL: model_param emg_channel_*), reading the channels
 * with q's EXPLORE_Q_ANALOG; on error w holds nothing.  explore_emg_work_free frees and
 * forgets the series (a second call does nothing). */
int explore_emg_compute(const stage_sql *q, const stage_params *pp, const compute_dyn_trial *ct, const char *map,
                        long long mvc_trial, size_t window, double gain, size_t i0, size_t i1, explore_emg_work *w,
                        pl_err *err);
void explore_emg_work_free(explore_emg_work *w);

#endif
