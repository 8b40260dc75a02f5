/* explore.c - what the four explorer stages share (explore.h, explore_int.h; MODEL.md 8
 * and 10; schema/006_explorer.sql): loading the trial as the dynamics stage builds it,
 * frame ranges, the baseline inverse dynamics, coordinate and muscle names, the stored
 * series of the explorer tables.
 *
 * The stages are one file each: whatif.c (`pitchlab whatif`), simulate.c (`simulate`),
 * emg.c (`emg`) and calibrate.c (`calibrate`, which runs simulate's and emg's computations).
 * Each loads the trial through compute_dyn_load_trial, so the arm, the muscle laws and the
 * kinematics are exactly those the dynamics stage uses, then drives a leaf module of src/sim
 * on copies: whatif.h (changes, window, peaks), simulate.h, calibrate.h, emg.h.  Options are
 * checked before anything is loaded where they can be; the result is written in one
 * transaction after the computation succeeded, so a failure stores nothing. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "explore/explore_int.h"

const char *const explore_muscle_names[NM] = {"biceps", "triceps", "deltoid", "pectoralis_major", "infraspinatus"};
const size_t explore_muscle_coord[NM] = {DYN_MODEL_ARM_ELBOW_FLEX, DYN_MODEL_ARM_ELBOW_FLEX, DYN_MODEL_ARM_GH_ABD, DYN_MODEL_ARM_GH_HABD,
                                         DYN_MODEL_ARM_GH_AXIAL};

/* ---- small helpers -------------------------------------------------------------------------- */

static const char *const query_files[EXPLORE_Q_N] = {
    [EXPLORE_Q_ANALOG] = "sql/queries/explore_analog.sql",
    [EXPLORE_Q_SET_SWITCHES] = "sql/queries/explore_set_switches.sql",
    [EXPLORE_Q_INSERT_SCENARIO] = "sql/queries/explore_insert_scenario.sql",
    [EXPLORE_Q_INSERT_PEAK] = "sql/queries/explore_insert_peak.sql",
    [EXPLORE_Q_INSERT_SIM] = "sql/queries/explore_insert_sim.sql",
    [EXPLORE_Q_INSERT_SIM_COORD] = "sql/queries/explore_insert_sim_coord.sql",
    [EXPLORE_Q_INSERT_EMG] = "sql/queries/explore_insert_emg.sql",
    [EXPLORE_Q_INSERT_SET] = "sql/queries/explore_insert_set.sql",
    [EXPLORE_Q_INSERT_SET_VALUE] = "sql/queries/explore_insert_set_value.sql",
};

int explore_sql_open(sqlite3 *db, unsigned which, stage_sql **q, pl_err *err)
{
    const char *names[EXPLORE_Q_N];
    for (size_t k = 0; k < EXPLORE_Q_N; k++)
        names[k] = which & EXPLORE_Q(k) ? query_files[k] : NULL;
    return stage_sql_open(db, names, EXPLORE_Q_N, q, err);
}

/* n doubles (stride apart) as a stored series (base/blob.h: the derived series' grid of
 * 2^-16 of the largest magnitude, predicted and compressed; migration 020);
 * SQLITE_NOMEM when out of memory. */
int explore_bind_blob(sqlite3_stmt *st, const char *name, const double *v, size_t n, size_t stride)
{
    double *b = malloc(n ? n * sizeof *b : 1);
    if (!b)
        return SQLITE_NOMEM;
    for (size_t i = 0; i < n; i++)
        b[i] = v[i * stride];
    int rc = db_bind_series(st, sqlite3_bind_parameter_index(st, name), b, n, 1);
    free(b);
    return rc;
}

/* Is there a row for one-parameter query sql with ?1 = text (or id when text is NULL)? */
int explore_row_exists(sqlite3 *db, const char *sql, const char *text, long long id)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        return 0;
    if (text)
        sqlite3_bind_text(st, 1, text, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_int64(st, 1, id);
    int found = sqlite3_step(st) == SQLITE_ROW;
    sqlite3_finalize(st);
    return found;
}

int explore_coord_index(const char *name, size_t len, size_t *k)
{
    for (size_t c = 0; c < NQ; c++) {
        const char *cn = sim_whatif_coord_name(c);
        if (cn && strlen(cn) == len && !strncmp(cn, name, len)) {
            *k = c;
            return 1;
        }
    }
    return 0;
}

int explore_muscle_index(const char *name, size_t len, size_t *k)
{
    for (size_t c = 0; c < NM; c++)
        if (strlen(explore_muscle_names[c]) == len && !strncmp(explore_muscle_names[c], name, len)) {
            *k = c;
            return 1;
        }
    return 0;
}

/* A comma-separated list of coordinate names into mask (NQ entries, zeroed first). */
int explore_parse_coords(const char *text, const char *what, unsigned char mask[NQ], size_t *count, pl_err *err)
{
    memset(mask, 0, NQ);
    *count = 0;
    if (!text)
        return PL_OK;
    for (const char *p = text;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        size_t k;
        if (!explore_coord_index(p, len, &k))
            return pl_fail(err, PL_EUSAGE, "%s: unknown coordinate \"%.*s\" (trunk_tilt, trunk_lean, trunk_rotation, "
                           "gh_abduction, gh_horizontal_abduction, gh_rotation, elbow_flexion, wrist_flexion, "
                           "wrist_ulnar_deviation, wrist_pronation, trunk_x, trunk_y, trunk_z)", what, (int)len, p);
        if (mask[k])
            return pl_fail(err, PL_EUSAGE, "%s: coordinate %s given twice", what, sim_whatif_coord_name(k));
        mask[k] = 1;
        (*count)++;
        if (!e)
            return PL_OK;
        p = e + 1;
    }
}

/* A comma-separated list of muscle names into mask. */
int explore_parse_muscles(const char *text, unsigned char mask[NM], size_t *count, pl_err *err)
{
    memset(mask, 0, NM);
    *count = 0;
    for (const char *p = text;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        size_t k;
        if (!explore_muscle_index(p, len, &k))
            return pl_fail(err, PL_EUSAGE, "unknown muscle \"%.*s\" (biceps, triceps, deltoid, pectoralis_major, "
                           "infraspinatus)", (int)len, p);
        if (mask[k])
            return pl_fail(err, PL_EUSAGE, "muscle %s given twice", explore_muscle_names[k]);
        mask[k] = 1;
        (*count)++;
        if (!e)
            return PL_OK;
        p = e + 1;
    }
}

int explore_parse_frames(const char *text, size_t *from, size_t *to, pl_err *err)
{
    if (!text || !from || !to)
        return pl_fail(err, PL_EUSAGE, "explore_parse_frames: NULL argument");
    char *end;
    const char *colon = strchr(text, ':');
    long long a = strtoll(text, &end, 10);
    int ok = colon && end == colon && end != text && a >= 0;
    long long b = ok ? strtoll(colon + 1, &end, 10) : 0;
    ok = ok && end != colon + 1 && *end == '\0' && b > a;
    if (!ok)
        return pl_fail(err, PL_EUSAGE, "--frames takes FROM:TO (0-based, TO exclusive, FROM < TO), not \"%s\"", text);
    *from = (size_t)a;
    *to = (size_t)b;
    return PL_OK;
}

/* Loads the trial (PL_ENOTFOUND naming a trial that does not exist at all). */
int explore_load_trial(sqlite3 *db, long long id, const char *set, compute_dyn_trial **ct, pl_err *err)
{
    *ct = NULL;
    if (id < 1)
        return pl_fail(err, PL_EUSAGE, "--trial takes a trial id (a positive number)");
    if (!explore_row_exists(db, "SELECT 1 FROM trial WHERE id = ?1", NULL, id))
        return pl_fail(err, PL_ENOTFOUND, "no trial %lld", id);
    int rc = compute_dyn_load_trial(db, id, "lagrange", set, ct, err);
    if (!rc && !((*ct)->rate > 0)) {
        compute_dyn_trial_free(*ct);
        *ct = NULL;
        rc = pl_fail(err, PL_EDATA, "trial %lld has no point rate", id);
    }
    return rc;
}

/* The frame range of the options, or the default of explore.h. */
int explore_frame_range(const compute_dyn_trial *ct, size_t from, size_t to, size_t *i0, size_t *i1, pl_err *err)
{
    if (from == 0 && to == 0) {
        if (ct->have_events && ct->ev_frame[EV_MIR] >= ct->ev_frame[EV_FC]) {
            *i0 = ct->ev_frame[EV_FC];
            *i1 = ct->ev_frame[EV_MIR] + 1;
        } else {
            *i0 = 0;
            *i1 = ct->nframes;
        }
        return PL_OK;
    }
    if (!(from < to) || to > ct->nframes)
        return pl_fail(err, PL_EUSAGE, "frames %zu:%zu are not inside trial %lld's %zu frames", from, to, ct->trial_id,
                       ct->nframes);
    *i0 = from;
    *i1 = to;
    return PL_OK;
}

int explore_range_valid(const compute_dyn_trial *ct, size_t i0, size_t i1, pl_err *err)
{
    for (size_t i = i0; i < i1; i++)
        if (!ct->valid[i])
            return pl_fail(err, PL_EDATA, "frame %zu of trial %lld has no kinematics (choose --frames without it)", i,
                           ct->trial_id);
    return PL_OK;
}

static void lagrange_nan(dyn_lagrange_result *r)
{
    for (size_t c = 0; c < DYN_MODEL_MAX_COORDS; c++) {
        r->net[c] = r->drive[c] = NAN;
        for (size_t k = 0; k < DYN_MODEL_MAX_MUSCLES; k++)
            r->muscle_q[k][c] = r->moment_arm[k][c] = NAN;
    }
    for (size_t k = 0; k < DYN_MODEL_MAX_MUSCLES; k++)
        r->length[k] = r->velocity[k] = r->force[k] = NAN;
}

/* Inverse dynamics of frames [i0, i1) into out[i - i0], the ball's mass dropped at ball
 * release as compute does; frames without kinematics or refused by the engine are NaN. */
void explore_run_inverse(const dyn_model *m0, long long ball_release, const double *q, const double *qd,
                         const double *qdd, const unsigned char *valid, size_t i0, size_t i1,
                         dyn_lagrange_result *out)
{
    dyn_model m = *m0;
    for (size_t i = 0; i < i1; i++) {
        if (ball_release >= 0 && (long long)i == ball_release)
            m.body[DYN_MODEL_ARM_BALL].mass = 0;
        if (i < i0)
            continue;
        dyn_lagrange_result *r = &out[i - i0];
        if (!valid[i] || dyn_lagrange_inverse(&m, &q[i * NQ], &qd[i * NQ], &qdd[i * NQ], r))
            lagrange_nan(r);
    }
}
