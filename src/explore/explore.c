/* explore.c - the explorer stages (explore.h; MODEL.md 8 and 10;
 * schema/006_explorer.sql).
 *
 * Each stage loads the trial through compute_dyn_load_trial, so the arm, the muscle laws and
 * the kinematics are exactly those the dynamics stage uses, then drives a leaf module of
 * src/sim on copies: whatif.h (changes, window, peaks), simulate.h, calibrate.h, emg.h.
 * Options are checked before anything is loaded where they can be; the result is written in
 * one transaction after the computation succeeded, so a failure stores nothing. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "compute/compute_dyn.h"
#include "base/blob.h"
#include "base/db.h"
#include "dyn/lagrange.h"
#include "dyn/model.h"
#include "explore/explore.h"
#include "sim/calibrate.h"
#include "sim/emg.h"
#include "sim/simulate.h"
#include "sim/whatif.h"
#include "base/version.h"

#define NQ DYN_ARM_NCOORD
#define NM DYN_ARM_NMUSCLE
#define MAX_PEAKS (NQ * (2 + NM))

static const char *const muscle_names[NM] = {"biceps", "triceps", "deltoid", "pectoralis_major", "infraspinatus"};
/* The coordinate each muscle's EMG moment is compared on: its main action in the arm. */
static const size_t muscle_coord[NM] = {DYN_ARM_ELBOW_FLEX, DYN_ARM_ELBOW_FLEX, DYN_ARM_GH_ABD, DYN_ARM_GH_HABD,
                                        DYN_ARM_GH_AXIAL};
enum { EV_FC = 0, EV_MIR = 3 };

/* ---- small helpers -------------------------------------------------------------------------- */

static void put_f64(unsigned char *b, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    for (int k = 0; k < 8; k++, u >>= 8)
        b[k] = (unsigned char)(u & 0xff);
}

static int prep(sqlite3 *db, const char *name, sqlite3_stmt **st, pl_err *err)
{
    const char *sql = db_query_text(name);
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    return db_prepare(db, sql, st, err);
}

static int bind_idx(sqlite3_stmt *st, const char *name)
{
    return sqlite3_bind_parameter_index(st, name);
}

static void bind_d(sqlite3_stmt *st, const char *name, double v)
{
    if (isfinite(v))
        sqlite3_bind_double(st, bind_idx(st, name), v);
    else
        sqlite3_bind_null(st, bind_idx(st, name));
}

static void bind_i(sqlite3_stmt *st, const char *name, long long v)
{
    sqlite3_bind_int64(st, bind_idx(st, name), v);
}

static void bind_t(sqlite3_stmt *st, const char *name, const char *v)
{
    if (v)
        sqlite3_bind_text(st, bind_idx(st, name), v, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, bind_idx(st, name));
}

/* n doubles (stride apart) as a little-endian float64 BLOB; SQLITE_NOMEM when out of memory. */
static int bind_blob(sqlite3_stmt *st, const char *name, const double *v, size_t n, size_t stride)
{
    unsigned char *b = malloc(n ? 8 * n : 1);
    if (!b)
        return SQLITE_NOMEM;
    for (size_t i = 0; i < n; i++)
        put_f64(b + 8 * i, v[i * stride]);
    int rc = sqlite3_bind_blob64(st, bind_idx(st, name), b, (sqlite3_uint64)(8 * n), SQLITE_TRANSIENT);
    free(b);
    return rc;
}

/* Steps an INSERT to completion; on success *id (may be NULL) gets the new row id. */
static int step_insert(sqlite3 *db, sqlite3_stmt *st, const char *what, long long *id, pl_err *err)
{
    int rc = sqlite3_step(st) == SQLITE_DONE ? PL_OK : db_fail(db, what, err);
    if (!rc && id)
        *id = sqlite3_last_insert_rowid(db);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return rc;
}

/* Is there a row for one-parameter query sql with ?1 = text (or id when text is NULL)? */
static int row_exists(sqlite3 *db, const char *sql, const char *text, long long id)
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

static int param(sqlite3 *db, const char *name, double *v, pl_err *err)
{
    if (db_param_double(db, name, v, err) || !isfinite(*v))
        return pl_fail(err, PL_EDATA, "model parameter %s is missing or not a finite number", name);
    return PL_OK;
}

static int coord_index(const char *name, size_t len, size_t *k)
{
    for (size_t c = 0; c < NQ; c++) {
        const char *cn = whatif_coord_name(c);
        if (cn && strlen(cn) == len && !strncmp(cn, name, len)) {
            *k = c;
            return 1;
        }
    }
    return 0;
}

static int muscle_index(const char *name, size_t len, size_t *k)
{
    for (size_t c = 0; c < NM; c++)
        if (strlen(muscle_names[c]) == len && !strncmp(muscle_names[c], name, len)) {
            *k = c;
            return 1;
        }
    return 0;
}

/* A comma-separated list of coordinate names into mask (NQ entries, zeroed first). */
static int parse_coords(const char *text, const char *what, unsigned char mask[NQ], size_t *count, pl_err *err)
{
    memset(mask, 0, NQ);
    *count = 0;
    if (!text)
        return PL_OK;
    for (const char *p = text;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        size_t k;
        if (!coord_index(p, len, &k))
            return pl_fail(err, PL_EUSAGE, "%s: unknown coordinate \"%.*s\" (trunk_tilt, trunk_lean, trunk_rotation, "
                           "gh_abduction, gh_horizontal_abduction, gh_rotation, elbow_flexion, wrist_flexion, "
                           "wrist_ulnar_deviation, wrist_pronation, trunk_x, trunk_y, trunk_z)", what, (int)len, p);
        if (mask[k])
            return pl_fail(err, PL_EUSAGE, "%s: coordinate %s given twice", what, whatif_coord_name(k));
        mask[k] = 1;
        (*count)++;
        if (!e)
            return PL_OK;
        p = e + 1;
    }
}

/* A comma-separated list of muscle names into mask. */
static int parse_muscles(const char *text, unsigned char mask[NM], size_t *count, pl_err *err)
{
    memset(mask, 0, NM);
    *count = 0;
    for (const char *p = text;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        size_t k;
        if (!muscle_index(p, len, &k))
            return pl_fail(err, PL_EUSAGE, "unknown muscle \"%.*s\" (biceps, triceps, deltoid, pectoralis_major, "
                           "infraspinatus)", (int)len, p);
        if (mask[k])
            return pl_fail(err, PL_EUSAGE, "muscle %s given twice", muscle_names[k]);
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
static int load_trial(sqlite3 *db, long long id, const char *set, compute_dyn_trial **ct, pl_err *err)
{
    *ct = NULL;
    if (id < 1)
        return pl_fail(err, PL_EUSAGE, "--trial takes a trial id (a positive number)");
    if (!row_exists(db, "SELECT 1 FROM trial WHERE id = ?1", NULL, id))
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
static int frame_range(const compute_dyn_trial *ct, size_t from, size_t to, size_t *i0, size_t *i1, pl_err *err)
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

static int range_valid(const compute_dyn_trial *ct, size_t i0, size_t i1, pl_err *err)
{
    for (size_t i = i0; i < i1; i++)
        if (!ct->valid[i])
            return pl_fail(err, PL_EDATA, "frame %zu of trial %lld has no kinematics (choose --frames without it)", i,
                           ct->trial_id);
    return PL_OK;
}

static void lagrange_nan(dyn_lagrange_result *r)
{
    for (size_t c = 0; c < DYN_MAX_COORDS; c++) {
        r->net[c] = r->drive[c] = NAN;
        for (size_t k = 0; k < DYN_MAX_MUSCLES; k++)
            r->muscle_q[k][c] = r->moment_arm[k][c] = NAN;
    }
    for (size_t k = 0; k < DYN_MAX_MUSCLES; k++)
        r->length[k] = r->velocity[k] = r->force[k] = NAN;
}

/* Inverse dynamics of frames [i0, i1) into out[i - i0], the ball's mass dropped at ball
 * release as compute does; frames without kinematics or refused by the engine are NaN. */
static void run_inverse(const dyn_model *m0, long long ball_release, const double *q, const double *qd,
                        const double *qdd, const unsigned char *valid, size_t i0, size_t i1,
                        dyn_lagrange_result *out)
{
    dyn_model m = *m0;
    for (size_t i = 0; i < i1; i++) {
        if (ball_release >= 0 && (long long)i == ball_release)
            m.body[DYN_ARM_BALL].mass = 0;
        if (i < i0)
            continue;
        dyn_lagrange_result *r = &out[i - i0];
        if (!valid[i] || dyn_lagrange_inverse(&m, &q[i * NQ], &qd[i * NQ], &qdd[i * NQ], r))
            lagrange_nan(r);
    }
}

/* ---- whatif -------------------------------------------------------------------------------- */

static const double DEG = 0.017453292519943295; /* pi / 180: model_param's joint ranges are in degrees */

void explore_whatif_free(explore_whatif_result *r)
{
    if (!r)
        return;
    free(r->peaks);
    free(r);
}

static int store_scenario(sqlite3 *db, const explore_whatif_opts *o, const compute_dyn_trial *ct,
                          explore_whatif_result *res, pl_err *err)
{
    size_t len = 1;
    for (size_t i = 0; i < o->nchange; i++)
        len += strlen(o->changes[i]) + 1;
    char *changes = malloc(len);
    if (!changes)
        return pl_fail(err, PL_ENOMEM, "out of memory for the scenario");
    changes[0] = '\0';
    for (size_t i = 0; i < o->nchange; i++) {
        if (i)
            strcat(changes, "\n");
        strcat(changes, o->changes[i]);
    }
    sqlite3_stmt *sc = NULL, *pk = NULL;
    int rc = prep(db, "sql/queries/explore_insert_scenario.sql", &sc, err);
    if (!rc)
        rc = prep(db, "sql/queries/explore_insert_peak.sql", &pk, err);
    if (!rc)
        rc = db_begin(db, err);
    if (!rc) {
        char now[32];
        db_now(now, sizeof now);
        bind_t(sc, ":name", o->save_name);
        bind_i(sc, ":trial_id", ct->trial_id);
        bind_t(sc, ":changes", changes);
        bind_t(sc, ":angle_window", res->cycle_window ? "cycle" : "constant");
        bind_d(sc, ":ramp_s", res->cycle_window ? res->ramp_s : NAN);
        bind_t(sc, ":muscle_set", ct->muscle_set);
        bind_i(sc, ":frame_from", (long long)res->frame_from);
        bind_i(sc, ":frame_to", (long long)res->frame_to);
        bind_t(sc, ":param_hash", ct->param_hash);
        bind_t(sc, ":pitchlab_version", pitchlab_version());
        bind_t(sc, ":created_at", now);
        rc = step_insert(db, sc, "storing whatif_scenario", &res->scenario_id, err);
        for (size_t k = 0; k < res->npeak && !rc; k++) {
            const explore_peak *p = &res->peaks[k];
            bind_i(pk, ":scenario_id", res->scenario_id);
            bind_t(pk, ":quantity", p->quantity);
            bind_d(pk, ":baseline", p->baseline);
            bind_d(pk, ":changed", p->changed);
            if (isfinite(p->baseline))
                bind_i(pk, ":baseline_frame", (long long)p->baseline_frame);
            if (isfinite(p->changed))
                bind_i(pk, ":changed_frame", (long long)p->changed_frame);
            rc = step_insert(db, pk, "storing whatif_peak", NULL, err);
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc) {
            db_rollback(db);
            res->scenario_id = 0;
        }
    }
    sqlite3_finalize(sc);
    sqlite3_finalize(pk);
    free(changes);
    return rc;
}

int explore_whatif(sqlite3 *db, const explore_whatif_opts *o, explore_whatif_result **out, pl_err *err)
{
    if (out)
        *out = NULL;
    if (!db || !o || !out || (o->nchange && !o->changes))
        return pl_fail(err, PL_EUSAGE, "explore_whatif: NULL argument");
    if (o->nchange < 1 || o->nchange > EXPLORE_MAX_CHANGES)
        return pl_fail(err, PL_EUSAGE, "whatif takes 1 to %d changes (--set), not %zu", EXPLORE_MAX_CHANGES,
                       o->nchange);
    whatif_change ch[EXPLORE_MAX_CHANGES];
    for (size_t i = 0; i < o->nchange; i++) {
        size_t pos = 0;
        int wrc = o->changes[i] ? whatif_parse(o->changes[i], &ch[i], &pos) : WHATIF_EINVAL;
        if (wrc)
            return pl_fail(err, PL_EUSAGE, "change \"%s\": %s at position %zu", o->changes[i] ? o->changes[i] : "",
                           whatif_strerror(wrc), pos);
    }
    if (o->save_name && (!o->save_name[0] ||
                         row_exists(db, "SELECT 1 FROM whatif_scenario WHERE name = ?1", o->save_name, 0)))
        return pl_fail(err, PL_EUSAGE, "--save: %s", o->save_name[0] ? "a scenario of that name is stored already"
                                                                      : "the scenario needs a name");
    compute_dyn_trial *ct;
    int rc = load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    if (rc)
        return rc;
    const size_t n = ct->nframes;
    explore_whatif_result *res = calloc(1, sizeof *res);
    double *t = malloc(n * sizeof *t);
    double *q = malloc(n * NQ * sizeof *q), *qd = malloc(n * NQ * sizeof *qd), *qdd = malloc(n * NQ * sizeof *qdd);
    dyn_lagrange_result *base = NULL, *chg = NULL;
    whatif_peak *rows = malloc(MAX_PEAKS * sizeof *rows);
    if (!res || !t || !q || !qd || !qdd || !rows)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the what-if of trial %lld", o->trial_id);
    dyn_arm_param arm = ct->arm;
    dyn_model m2;
    for (size_t i = 0; i < o->nchange && !rc; i++) {
        int wrc = whatif_apply_param(&ch[i], &arm);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "change \"%s\": %s", o->changes[i], whatif_strerror(wrc));
    }
    if (!rc) {
        int mrc = dyn_arm_build(&arm, &m2);
        if (mrc)
            rc = pl_fail(err, PL_EDATA, "the changed arm: %s", dyn_model_strerror(mrc));
    }
    whatif_window w;
    memset(&w, 0, sizeof w);
    if (!rc) {
        for (size_t i = 0; i < n; i++)
            t[i] = (double)i / ct->rate;
        memcpy(q, ct->q, n * NQ * sizeof *q);
        memcpy(qd, ct->qd, n * NQ * sizeof *qd);
        memcpy(qdd, ct->qdd, n * NQ * sizeof *qdd);
        res->trial_id = ct->trial_id;
        rc = frame_range(ct, 0, 0, &res->frame_from, &res->frame_to, err);
    }
    if (!rc && ct->have_events) {
        rc = param(db, "whatif_ramp_s", &res->ramp_s, err);
        int wrc = rc ? 0 : whatif_window_cycle(t[ct->ev_frame[EV_FC]], t[ct->ev_frame[EV_MIR]], res->ramp_s, &w);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "the what-if window: %s (whatif_ramp_s = %g)", whatif_strerror(wrc),
                         res->ramp_s);
        res->cycle_window = 1;
    } else {
        w.constant = 1;
    }
    for (size_t i = 0; i < o->nchange && !rc; i++) {
        int wrc = whatif_apply_motion(&ch[i], &w, t, n, NQ, q, qd, qdd);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "change \"%s\": %s", o->changes[i], whatif_strerror(wrc));
    }
    /* Every changed angle stays within its joint's range (model_param joint_range_*).  A
     * velocity change moves its angle by the integral of the change, which the check leaves
     * alone: the dissertation's +500 deg/s internal-rotation scenario (MODEL.md 10) turns the
     * arm about 135 deg further over the cycle, beyond any anatomical range. */
    for (size_t i = 0; i < o->nchange && !rc; i++) {
        if (ch[i].target != WHATIF_ANGLE)
            continue;
        const char *cn = whatif_coord_name(ch[i].coord);
        char lo_name[96], hi_name[96];
        snprintf(lo_name, sizeof lo_name, "joint_range_%s_min_deg", cn);
        snprintf(hi_name, sizeof hi_name, "joint_range_%s_max_deg", cn);
        double lo, hi, x = NAN;
        size_t f = 0;
        rc = param(db, lo_name, &lo, err);
        if (!rc)
            rc = param(db, hi_name, &hi, err);
        int wrc = rc ? 0 : whatif_check_range(q, ct->valid, n, NQ, ch[i].coord, lo * DEG, hi * DEG, &f, &x);
        if (wrc == WHATIF_EVALUE)
            rc = pl_fail(err, PL_EUSAGE, "change \"%s\" takes %s to %.4g deg at frame %zu (measured %.4g deg), outside "
                         "the joint's range %g..%g deg (model_param %s, %s)", o->changes[i], cn, x / DEG, f,
                         ct->q[f * NQ + ch[i].coord] / DEG, lo, hi, lo_name, hi_name);
        else if (wrc)
            rc = pl_fail(err, PL_EDATA, "%s, %s: %s", lo_name, hi_name, whatif_strerror(wrc));
    }
    const size_t i0 = res ? res->frame_from : 0, i1 = res ? res->frame_to : 0;
    if (!rc) {
        /* Both runs over frames [0, i1) so that the ball is dropped at its frame; peaks use
         * [i0, i1). */
        base = malloc((i1 > 0 ? i1 : 1) * sizeof *base);
        chg = malloc((i1 > 0 ? i1 : 1) * sizeof *chg);
        if (!base || !chg)
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the what-if of trial %lld", o->trial_id);
    }
    size_t nrows = 0;
    if (!rc) {
        run_inverse(&ct->model, ct->ball_release, ct->q, ct->qd, ct->qdd, ct->valid, 0, i1, base);
        run_inverse(&m2, ct->ball_release, q, qd, qdd, ct->valid, 0, i1, chg);
        int wrc = whatif_peaks(&ct->model, base, chg, i1, i0, i1, rows, MAX_PEAKS, &nrows);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "what-if peaks: %s", whatif_strerror(wrc));
    }
    if (!rc && !(res->peaks = calloc(nrows ? nrows : 1, sizeof *res->peaks)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the what-if peaks");
    for (size_t k = 0; k < nrows && !rc; k++) {
        explore_peak *p = &res->peaks[k];
        int wrc = whatif_peak_name(&ct->model, &rows[k], p->quantity, sizeof p->quantity);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "what-if peak name: %s", whatif_strerror(wrc));
        p->baseline = rows[k].baseline;
        p->changed = rows[k].changed;
        p->baseline_frame = rows[k].baseline_frame;
        p->changed_frame = rows[k].changed_frame;
        res->npeak = k + 1;
    }
    if (!rc && o->save_name)
        rc = store_scenario(db, o, ct, res, err);
    free(t);
    free(q);
    free(qd);
    free(qdd);
    free(base);
    free(chg);
    free(rows);
    compute_dyn_trial_free(ct);
    if (rc) {
        explore_whatif_free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}

/* ---- simulate ------------------------------------------------------------------------------- */

typedef struct parsed_switch {
    size_t coord;
    int rising;
    double threshold;
    whatif_change change;
} parsed_switch;

/* "COORD>VALUE[deg|rad]:MUSCLE.PROP OP VALUE[unit]" (or "<" for a falling threshold). */
static int parse_switch(const char *text, parsed_switch *s, pl_err *err)
{
    const char *colon = text ? strchr(text, ':') : NULL;
    const char *cmp = text ? strpbrk(text, "<>") : NULL;
    if (!colon || !cmp || cmp > colon)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": expected COORD>VALUE:MUSCLE.PROPERTY OP VALUE, e.g. "
                       "'elbow_flexion>2.3:biceps.stiffness*=2'", text ? text : "");
    if (!coord_index(text, (size_t)(cmp - text), &s->coord))
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": unknown coordinate \"%.*s\"", text, (int)(cmp - text), text);
    s->rising = *cmp == '>';
    char num[64];
    size_t len = (size_t)(colon - cmp - 1);
    if (len == 0 || len >= sizeof num)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": no threshold", text);
    memcpy(num, cmp + 1, len);
    num[len] = '\0';
    char *end;
    double v = strtod(num, &end);
    double scale = 1;
    if (!strcmp(end, "deg"))
        scale = M_PI / 180.0;
    else if (*end && strcmp(end, "rad") && strcmp(end, "m"))
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": threshold \"%s\" is not a number with deg, rad or m", text,
                       num);
    if (end == num || !isfinite(v))
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": threshold \"%s\" is not a number", text, num);
    s->threshold = v * scale;
    size_t pos = 0;
    int wrc = whatif_parse(colon + 1, &s->change, &pos);
    if (wrc)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": %s at position %zu of \"%s\"", text, whatif_strerror(wrc), pos,
                       colon + 1);
    if (s->change.target != WHATIF_MUSCLE)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": a switch changes a muscle property (MUSCLE.stiffness, "
                       ".damping or .rest_length)", text);
    return PL_OK;
}

static int parse_stepper(const char *name, int *stepper, pl_err *err)
{
    static const char *const names[4] = {"rk8pd", "rkf45", "rkck", "msadams"};
    static const int codes[4] = {DYN_FWD_RK8PD, DYN_FWD_RKF45, DYN_FWD_RKCK, DYN_FWD_MSADAMS};
    for (int k = 0; k < 4; k++)
        if (!strcmp(name ? name : "rk8pd", names[k])) {
            *stepper = codes[k];
            return PL_OK;
        }
    return pl_fail(err, PL_EUSAGE, "--stepper takes rk8pd, rkf45, rkck or msadams, not \"%s\"", name);
}

/* Tolerances of the options or model_param, checked. */
static int tolerances(sqlite3 *db, double rtol, double atol, double *r, double *a, pl_err *err)
{
    int rc = PL_OK;
    *r = rtol;
    *a = atol;
    if (isnan(*r))
        rc = param(db, "sim_rtol", r, err);
    if (!rc && isnan(*a))
        rc = param(db, "sim_atol", a, err);
    if (!rc && (!(*r >= 0) || !(*a >= 0) || !isfinite(*r) || !isfinite(*a) || (*r == 0 && *a == 0)))
        rc = pl_fail(err, PL_EUSAGE, "--rtol and --atol must be >= 0 and not both 0 (%g, %g)", *r, *a);
    return rc;
}

/* The simulation setup shared by simulate and calibrate --target motion. */
typedef struct sim_setup {
    unsigned char free_mask[NQ], locked_mask[NQ];
    size_t nfree, nlocked;
    sim_switch sw[EXPLORE_MAX_SWITCHES];
    sim_config cfg;
} sim_setup;

static int setup_sim(sqlite3 *db, const compute_dyn_trial *ct, const parsed_switch *ps, size_t nswitch,
                     double load_kg, double rtol, double atol, int stepper, size_t max_steps, sim_setup *s,
                     pl_err *err)
{
    for (size_t k = 0; k < nswitch; k++) {
        dyn_arm_param a = ct->arm;
        int wrc = whatif_apply_param(&ps[k].change, &a);
        if (wrc)
            return pl_fail(err, PL_EUSAGE, "--switch %zu: %s", k + 1, whatif_strerror(wrc));
        s->sw[k].muscle = ps[k].change.muscle;
        s->sw[k].coord = ps[k].coord;
        s->sw[k].threshold = ps[k].threshold;
        s->sw[k].rising = ps[k].rising;
        s->sw[k].law = a.muscle[ps[k].change.muscle].law;
    }
    double max_speed;
    int rc = param(db, "sim_max_speed_rad_s", &max_speed, err);
    if (rc)
        return rc;
    sim_config *c = &s->cfg;
    memset(c, 0, sizeof *c);
    c->free_mask = s->free_mask;
    c->locked_mask = s->nlocked ? s->locked_mask : NULL;
    /* The hand-held load takes the ball's place at the hand's end for the whole run. */
    c->load_body = DYN_ARM_BALL;
    c->load_mass = load_kg;
    c->nswitch = nswitch;
    c->switches = s->sw;
    c->ode.stepper = stepper;
    c->ode.h0 = 1e-4;
    c->ode.epsabs = atol;
    c->ode.epsrel = rtol;
    c->ode.max_steps = max_steps ? max_steps : 100000;
    c->switch_tol = 1e-5;
    c->max_speed = max_speed > 0 ? max_speed : 0;
    return PL_OK;
}

/* Appends the phase-switched laws stored with muscle set ct->muscle_set to s's switches. */
static int set_switches(sqlite3 *db, const compute_dyn_trial *ct, sim_setup *s, pl_err *err)
{
    if (!strcmp(ct->muscle_set, "default"))
        return PL_OK;
    sqlite3_stmt *st;
    int rc = prep(db, "sql/queries/explore_set_switches.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, ct->muscle_set, -1, SQLITE_TRANSIENT);
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        const char *text = (const char *)sqlite3_column_text(st, 1);
        parsed_switch ps;
        if (s->cfg.nswitch == EXPLORE_MAX_SWITCHES) {
            rc = pl_fail(err, PL_EUSAGE, "muscle set \"%s\" and --switch give more than %d switches", ct->muscle_set,
                         EXPLORE_MAX_SWITCHES);
            break;
        }
        rc = parse_switch(text, &ps, err);
        dyn_arm_param a = ct->arm;
        if (!rc && whatif_apply_param(&ps.change, &a))
            rc = pl_fail(err, PL_EDATA, "muscle set \"%s\": switch \"%s\" cannot be applied", ct->muscle_set, text);
        if (rc)
            break;
        sim_switch *w = &s->sw[s->cfg.nswitch++];
        w->muscle = ps.change.muscle;
        w->coord = ps.coord;
        w->threshold = ps.threshold;
        w->rising = ps.rising;
        w->law = a.muscle[ps.change.muscle].law;
        double *const field[3] = {&w->law.k1, &w->law.k2, &w->law.mu};
        for (int f = 0; f < 3; f++)
            if (sqlite3_column_type(st, 2 + f) != SQLITE_NULL)
                *field[f] = sqlite3_column_double(st, 2 + f);
    }
    sqlite3_finalize(st);
    return rc;
}

/* Overrides entries of v (NQ values) from "COORD=VALUE[unit],..." (rate: velocity units). */
static int parse_initial(const char *text, int rate, double v[NQ], pl_err *err)
{
    const char *opt = rate ? "--qdot0" : "--q0";
    for (const char *p = text; p;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        const char *eq = memchr(p, '=', len);
        size_t k;
        char num[64];
        if (!eq || !coord_index(p, (size_t)(eq - p), &k) || len - (size_t)(eq - p) - 1 >= sizeof num)
            return pl_fail(err, PL_EUSAGE, "%s takes COORD=VALUE,... with a known coordinate, not \"%.*s\"", opt,
                           (int)len, p);
        memcpy(num, eq + 1, len - (size_t)(eq - p) - 1);
        num[len - (size_t)(eq - p) - 1] = '\0';
        char *end;
        double x = strtod(num, &end);
        int trans = k < DYN_ARM_TRUNK_TILT;
        double scale = -1;
        if (end == num || !isfinite(x))
            scale = -1;
        else if (!rate && (!strcmp(end, trans ? "m" : "rad") || (!trans && !strcmp(end, "deg"))))
            scale = !strcmp(end, "deg") ? M_PI / 180.0 : 1.0;
        else if (rate && (!strcmp(end, trans ? "m/s" : "rad/s") || (!trans && (!strcmp(end, "dps") ||
                                                                           !strcmp(end, "deg/s")))))
            scale = strncmp(end, "d", 1) ? 1.0 : M_PI / 180.0;
        if (scale < 0)
            return pl_fail(err, PL_EUSAGE, "%s: \"%s\" is not a number with a unit (%s)", opt, num,
                           rate ? (trans ? "m/s" : "dps, deg/s or rad/s") : (trans ? "m" : "deg or rad"));
        v[k] = x * scale;
        p = e ? e + 1 : NULL;
    }
    return PL_OK;
}

void explore_sim_free(explore_sim_result *r)
{
    if (!r)
        return;
    for (size_t k = 0; k < r->ncoord; k++) {
        free(r->coord[k].simulated);
        free(r->coord[k].simulated_rate);
        free(r->coord[k].measured);
    }
    free(r->time);
    free(r);
}

static int store_sim(sqlite3 *db, const explore_sim_opts *o, const compute_dyn_trial *ct, const sim_setup *s,
                     explore_sim_result *res, pl_err *err)
{
    char locked[512] = "", sw[2048] = "";
    for (size_t k = 0; k < NQ; k++)
        if (s->locked_mask[k]) {
            size_t l = strlen(locked);
            snprintf(locked + l, sizeof locked - l, "%s%s", l ? "," : "", whatif_coord_name(k));
        }
    for (size_t k = 0; k < o->nswitch; k++) {
        size_t l = strlen(sw);
        snprintf(sw + l, sizeof sw - l, "%s%s", l ? "\n" : "", o->switches[k]);
    }
    char free_list[512] = "";
    for (size_t k = 0; k < res->ncoord; k++) {
        size_t l = strlen(free_list);
        snprintf(free_list + l, sizeof free_list - l, "%s%s", l ? "," : "", res->coord[k].name);
    }
    static const char *const steppers[4] = {"rk8pd", "rkf45", "rkck", "msadams"};
    sqlite3_stmt *si = NULL, *sc = NULL;
    int rc = prep(db, "sql/queries/explore_insert_sim.sql", &si, err);
    if (!rc)
        rc = prep(db, "sql/queries/explore_insert_sim_coord.sql", &sc, err);
    if (!rc)
        rc = db_begin(db, err);
    if (!rc) {
        char now[32];
        db_now(now, sizeof now);
        bind_i(si, ":trial_id", ct->trial_id);
        bind_t(si, ":free_coords", free_list);
        bind_t(si, ":locked_coords", locked[0] ? locked : NULL);
        bind_d(si, ":load_mass_kg", s->cfg.load_mass);
        char initial[400];
        snprintf(initial, sizeof initial, "first frame: q and qd of the kinematics%s%s%s%s",
                 o->initial_q ? "; q0 " : "", o->initial_q ? o->initial_q : "", o->initial_qdot ? "; qdot0 " : "",
                 o->initial_qdot ? o->initial_qdot : "");
        bind_t(si, ":initial", initial);
        bind_t(si, ":muscle_set", ct->muscle_set);
        bind_t(si, ":switches", sw[0] ? sw : NULL);
        bind_t(si, ":stepper", steppers[s->cfg.ode.stepper]);
        bind_d(si, ":rtol", s->cfg.ode.epsrel);
        bind_d(si, ":atol", s->cfg.ode.epsabs);
        bind_d(si, ":h0", s->cfg.ode.h0);
        bind_i(si, ":max_steps", (long long)s->cfg.ode.max_steps);
        bind_i(si, ":frame_from", (long long)res->frame_from);
        bind_i(si, ":frame_to", (long long)res->frame_to);
        bind_i(si, ":frames", (long long)res->frames);
        bind_t(si, ":param_hash", ct->param_hash);
        bind_t(si, ":pitchlab_version", pitchlab_version());
        bind_t(si, ":created_at", now);
        if (bind_blob(si, ":time_s", res->time, res->frames, 1))
            rc = pl_fail(err, PL_ENOMEM, "out of memory storing the simulation");
        if (!rc)
            rc = step_insert(db, si, "storing simulation", &res->simulation_id, err);
        for (size_t k = 0; k < res->ncoord && !rc; k++) {
            const explore_sim_coord *c = &res->coord[k];
            bind_i(sc, ":simulation_id", res->simulation_id);
            bind_t(sc, ":coord", c->name);
            bind_d(sc, ":pearson_r", c->pearson_r);
            bind_d(sc, ":rms", c->rms);
            if (bind_blob(sc, ":simulated", c->simulated, res->frames, 1) ||
                bind_blob(sc, ":measured", c->measured, res->frames, 1))
                rc = pl_fail(err, PL_ENOMEM, "out of memory storing the simulation");
            if (!rc)
                rc = step_insert(db, sc, "storing simulation_coord", NULL, err);
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc) {
            db_rollback(db);
            res->simulation_id = 0;
        }
    }
    sqlite3_finalize(si);
    sqlite3_finalize(sc);
    return rc;
}

/* Options of simulate (and calibrate's motion target) that need no trial. */
static int sim_options(const char *free_coords, const char *locked_coords, double load_kg,
                       const char *const *switches, size_t nswitch, sim_setup *s, parsed_switch *ps, pl_err *err)
{
    memset(s, 0, sizeof *s);
    if (!free_coords || !free_coords[0])
        return pl_fail(err, PL_EUSAGE, "--free needs at least one coordinate, e.g. elbow_flexion");
    int rc = parse_coords(free_coords, "--free", s->free_mask, &s->nfree, err);
    if (!rc)
        rc = parse_coords(locked_coords, "--lock", s->locked_mask, &s->nlocked, err);
    for (size_t k = 0; k < NQ && !rc; k++)
        if (s->free_mask[k] && s->locked_mask[k])
            rc = pl_fail(err, PL_EUSAGE, "coordinate %s is both free and locked", whatif_coord_name(k));
    if (!rc && (!(load_kg >= 0) || !isfinite(load_kg)))
        rc = pl_fail(err, PL_EUSAGE, "the hand-held mass must be >= 0 kg, not %g", load_kg);
    if (!rc && nswitch > EXPLORE_MAX_SWITCHES)
        rc = pl_fail(err, PL_EUSAGE, "at most %d --switch options", EXPLORE_MAX_SWITCHES);
    for (size_t k = 0; k < nswitch && !rc; k++)
        rc = parse_switch(switches[k], &ps[k], err);
    return rc;
}

/* A sim_run failure as a one-line error. */
static int sim_failure(int src, const sim_report *rep, const double *t, size_t i0, pl_err *err)
{
    if (src == SIM_EDIVERGE || src == SIM_ESINGULAR || src == SIM_EMODEL) {
        size_t f = rep->nframe_done;
        return pl_fail(err, PL_EDATA, "the simulation diverged after frame %zu (t = %.4f s): %s (%s); nothing stored",
                       i0 + (f ? f - 1 : 0), t[f ? f - 1 : 0], sim_strerror(src),
                       rep->forward_status ? dyn_forward_strerror(rep->forward_status) : "no driver error");
    }
    return pl_fail(err, src == SIM_ETIME ? PL_EUSAGE : PL_EDATA, "simulation: %s", sim_strerror(src));
}

int explore_simulate(sqlite3 *db, const explore_sim_opts *o, explore_sim_result **out, pl_err *err)
{
    if (out)
        *out = NULL;
    if (!db || !o || !out || (o->nswitch && !o->switches))
        return pl_fail(err, PL_EUSAGE, "explore_simulate: NULL argument");
    sim_setup *s = calloc(1, sizeof *s);
    if (!s)
        return pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
    parsed_switch ps[EXPLORE_MAX_SWITCHES];
    int stepper = 0;
    double rtol = 0, atol = 0;
    int rc = sim_options(o->free_coords, o->locked_coords, o->load_mass_kg, o->switches, o->nswitch, s, ps, err);
    if (!rc)
        rc = parse_stepper(o->stepper, &stepper, err);
    if (!rc)
        rc = tolerances(db, o->rtol, o->atol, &rtol, &atol, err);
    compute_dyn_trial *ct = NULL;
    if (!rc)
        rc = load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    if (!rc)
        rc = setup_sim(db, ct, ps, o->nswitch, o->load_mass_kg, rtol, atol, stepper, o->max_steps, s, err);
    if (!rc)
        rc = set_switches(db, ct, s, err);
    size_t i0 = 0, i1 = 0;
    if (!rc)
        rc = frame_range(ct, o->frame_from, o->frame_to, &i0, &i1, err);
    if (!rc)
        rc = range_valid(ct, i0, i1, err);
    const size_t nf = i1 - i0;
    if (!rc && nf < 3)
        rc = pl_fail(err, PL_EUSAGE, "a simulation needs at least 3 frames, not %zu", nf);
    explore_sim_result *res = rc ? NULL : calloc(1, sizeof *res);
    double *qs = rc ? NULL : malloc(nf * NQ * sizeof *qs), *qv = rc ? NULL : malloc(nf * NQ * sizeof *qv);
    if (!rc && (!res || !qs || !qv))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
    if (!rc && !(res->time = malloc(nf * sizeof *res->time)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
    sim_report rep;
    memset(&rep, 0, sizeof rep);
    double q0[NQ], qd0[NQ];
    if (!rc) {
        res->trial_id = ct->trial_id;
        res->frame_from = i0;
        res->frame_to = i1;
        res->frames = nf;
        for (size_t j = 0; j < nf; j++)
            res->time[j] = (double)(i0 + j) / ct->rate;
        /* The kinematics' own velocities start the free coordinates (better than a spline's
         * end slope, and exact when the stored motion came from a simulation). */
        memcpy(q0, &ct->q[i0 * NQ], sizeof q0);
        memcpy(qd0, &ct->qd[i0 * NQ], sizeof qd0);
        if (o->initial_q)
            rc = parse_initial(o->initial_q, 0, q0, err);
        if (!rc && o->initial_qdot)
            rc = parse_initial(o->initial_qdot, 1, qd0, err);
        s->cfg.q0 = q0;
        s->cfg.qdot0 = qd0;
    }
    if (!rc) {
        int src = sim_run(&ct->model, &s->cfg, res->time, nf, &ct->q[i0 * NQ], qs, qv, &rep);
        if (src)
            rc = sim_failure(src, &rep, res->time, i0, err);
    }
    for (size_t k = 0; k < NQ && !rc; k++) {
        if (!s->free_mask[k])
            continue;
        explore_sim_coord *c = &res->coord[res->ncoord++];
        snprintf(c->name, sizeof c->name, "%s", whatif_coord_name(k));
        c->pearson_r = rep.pearson_r[k];
        c->rms = rep.rms[k];
        c->simulated = malloc(nf * sizeof *c->simulated);
        c->simulated_rate = malloc(nf * sizeof *c->simulated_rate);
        c->measured = malloc(nf * sizeof *c->measured);
        if (!c->simulated || !c->simulated_rate || !c->measured) {
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
            break;
        }
        for (size_t j = 0; j < nf; j++) {
            c->simulated[j] = qs[j * NQ + k];
            c->simulated_rate[j] = qv[j * NQ + k];
            c->measured[j] = ct->q[(i0 + j) * NQ + k];
        }
    }
    for (size_t k = 0; k < EXPLORE_MAX_SWITCHES && res; k++)
        res->switch_time[k] = k < s->cfg.nswitch && !rc ? rep.switch_time[k] : NAN;
    if (res)
        res->nswitch = s->cfg.nswitch;
    if (!rc && o->store)
        rc = store_sim(db, o, ct, s, res, err);
    free(qs);
    free(qv);
    free(s);
    compute_dyn_trial_free(ct);
    if (rc) {
        explore_sim_free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}

/* ---- EMG ------------------------------------------------------------------------------------ */

/* The frame envelope of channel `label` of trial `trial` (nframe values, malloc'd into *env).
 * nframe_out (may be NULL) gets the trial's frames; the envelope covers them all. */
static int channel_envelope(sqlite3 *db, long long trial, const char *label, size_t window, double **env,
                            size_t *nframe_out, pl_err *err)
{
    *env = NULL;
    sqlite3_stmt *st;
    int rc = prep(db, "sql/queries/explore_analog.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial);
    sqlite3_bind_text(st, 2, label, -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOTFOUND, "trial %lld has no analog channel \"%s\"", trial, label);
    }
    double arate = sqlite3_column_double(st, 0), prate = sqlite3_column_double(st, 3);
    long long ns = sqlite3_column_int64(st, 1), nfr = sqlite3_column_int64(st, 4);
    size_t count = db_column_series_count(st, 2, 4);
    double spf_d = prate > 0 ? arate / prate : 0;
    size_t spf = spf_d >= 1 ? (size_t)floor(spf_d + 0.5) : 0;
    if (!spf || fabs(spf_d - (double)spf) > 1e-6 * spf_d || ns < 1 || nfr < 1 || count != (size_t)ns) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_EDATA, "trial %lld, channel \"%s\": analog rate %g Hz is not a whole multiple of the "
                       "point rate %g Hz, or its samples are damaged", trial, label, arate, prate);
    }
    size_t n = (size_t)ns, nframe = (size_t)nfr;
    if (window > n) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_EUSAGE, "--window %zu samples is longer than trial %lld (%zu analog samples)", window,
                       trial, n);
    }
    double *raw = malloc(n * sizeof *raw);
    double *e = malloc(nframe * sizeof *e);
    if (!raw || !e) {
        free(raw);
        free(e);
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOMEM, "out of memory for EMG channel \"%s\"", label);
    }
    int brc = db_column_series(st, 2, n, raw);
    sqlite3_finalize(st);
    if (brc) {
        free(raw);
        free(e);
        return pl_fail(err, PL_EDATA, "trial %lld, channel \"%s\": %s", trial, label, blob_strerror(brc));
    }
    /* The C3D values are already (raw - offset) x scale x gen_scale. */
    int erc = emg_envelope(raw, n, 0.0, 1.0, 1.0, window, spf, nframe, e);
    free(raw);
    if (erc) {
        free(e);
        return pl_fail(err, erc == EMG_EWINDOW ? PL_EUSAGE : PL_EDATA, "trial %lld, EMG channel \"%s\": %s", trial,
                       label, emg_strerror(erc));
    }
    *env = e;
    if (nframe_out)
        *nframe_out = nframe;
    return PL_OK;
}

/* muscle -> channel from the map text, else model_param emg_channel_<muscle>. */
static int emg_map(sqlite3 *db, const char *map, char chan[NM][EXPLORE_NAME_MAX], pl_err *err)
{
    memset(chan, 0, NM * EXPLORE_NAME_MAX);
    if (!map) {
        for (size_t k = 0; k < NM; k++) {
            char name[96];
            pl_err ignore;
            snprintf(name, sizeof name, "emg_channel_%s", muscle_names[k]);
            if (db_param_text(db, name, chan[k], EXPLORE_NAME_MAX, &ignore))
                chan[k][0] = '\0';
        }
        for (size_t k = 0; k < NM; k++)
            if (chan[k][0])
                return PL_OK;
        return pl_fail(err, PL_EUSAGE, "no EMG channel map: give --map muscle=CHANNEL,...");
    }
    for (const char *p = map;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        const char *eq = memchr(p, '=', len);
        size_t k;
        if (!eq || eq == p || (size_t)(eq - p) + 1 >= len)
            return pl_fail(err, PL_EUSAGE, "--map takes muscle=CHANNEL,..., not \"%.*s\"", (int)len, p);
        if (!muscle_index(p, (size_t)(eq - p), &k))
            return pl_fail(err, PL_EUSAGE, "--map: unknown muscle \"%.*s\" (biceps, triceps, deltoid, "
                           "pectoralis_major, infraspinatus)", (int)(eq - p), p);
        size_t cl = len - (size_t)(eq - p) - 1;
        if (chan[k][0] || cl >= EXPLORE_NAME_MAX)
            return pl_fail(err, PL_EUSAGE, "--map: muscle %s given twice or its channel name is too long",
                           muscle_names[k]);
        memcpy(chan[k], eq + 1, cl);
        chan[k][cl] = '\0';
        if (!e)
            return PL_OK;
        p = e + 1;
    }
}

/* EMG-based and model muscle moments over frames [i0, i1) for the mapped muscles. */
typedef struct emg_work {
    size_t nmuscle;
    size_t muscle[NM];
    char channel[NM][EXPLORE_NAME_MAX];
    double mvc_max[NM];
    double *emg_q[NM], *model_q[NM];  /* (i1 - i0) values each */
} emg_work;

/* Frees the series and forgets them, so a second call (the caller's cleanup after a failed
 * emg_compute) does nothing. */
static void emg_work_free(emg_work *w)
{
    for (size_t k = 0; k < NM; k++) {
        free(w->emg_q[k]);
        free(w->model_q[k]);
        w->emg_q[k] = w->model_q[k] = NULL;
    }
}

static int emg_compute(sqlite3 *db, const compute_dyn_trial *ct, const char *map, long long mvc_trial,
                       size_t window, double gain, size_t i0, size_t i1, emg_work *w, pl_err *err)
{
    memset(w, 0, sizeof *w);
    char chan[NM][EXPLORE_NAME_MAX];
    int rc = emg_map(db, map, chan, err);
    double gamma = 0;
    if (!rc)
        rc = param(db, "emg_length_gamma", &gamma, err);
    const size_t nf = i1 - i0;
    dyn_lagrange_result *lr = rc ? NULL : malloc((i1 ? i1 : 1) * sizeof *lr);
    if (!rc && !lr)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the EMG moments");
    if (!rc)
        run_inverse(&ct->model, ct->ball_release, ct->q, ct->qd, ct->qdd, ct->valid, 0, i1, lr);
    for (size_t k = 0; k < NM && !rc; k++) {
        if (!chan[k][0])
            continue;
        size_t j = w->nmuscle++;
        w->muscle[j] = k;
        memcpy(w->channel[j], chan[k], sizeof w->channel[j]);
        double *env = NULL, *mvc = NULL;
        size_t nframe = 0, nmvc = 0;
        rc = channel_envelope(db, ct->trial_id, chan[k], window, &env, &nframe, err);
        if (!rc && nframe != ct->nframes)
            rc = pl_fail(err, PL_EDATA, "trial %lld: %zu analog frames but %zu point frames", ct->trial_id, nframe,
                         ct->nframes);
        if (!rc && mvc_trial && mvc_trial != ct->trial_id)
            rc = channel_envelope(db, mvc_trial, chan[k], window, &mvc, &nmvc, err);
        if (!rc) {
            int erc = mvc ? emg_max(mvc, nmvc, &w->mvc_max[j]) : emg_max(env, nframe, &w->mvc_max[j]);
            if (!erc && !(w->mvc_max[j] > 0))
                erc = EMG_ERANGE;
            if (erc)
                rc = pl_fail(err, PL_EDATA, "MVC trial %lld, channel \"%s\": no signal to normalise by (%s)",
                             mvc ? mvc_trial : ct->trial_id, chan[k], emg_strerror(erc));
        }
        if (!rc) {
            w->emg_q[j] = malloc(nf * sizeof(double));
            w->model_q[j] = malloc(nf * sizeof(double));
            if (!w->emg_q[j] || !w->model_q[j])
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the EMG moments");
        }
        const dyn_muscle_law *law = &ct->model.muscle[k].law;
        double pcsa = 0;
        if (!rc) {
            char name[96];
            snprintf(name, sizeof name, "muscle_%s_pcsa_cm2", muscle_names[k]);
            rc = param(db, name, &pcsa, err);
        }
        emg_moment_param mp = {.gain = gain, .pcsa_cm2 = pcsa, .rest_length = law->e1, .gamma = gamma,
                               .vmax = law->vmax, .c_short = law->hill_short, .c_max = law->hill_len_max,
                               .c_len = law->hill_len};
        const size_t c = muscle_coord[k];
        for (size_t i = 0; i < nf && !rc; i++) {
            const dyn_lagrange_result *r = &lr[i0 + i];
            w->model_q[j][i] = r->muscle_q[k][c];
            double a = env[i0 + i] / w->mvc_max[j], Q = NAN;
            if (isfinite(r->length[k]) && isfinite(a)) {
                int erc = emg_moment(&mp, a, r->length[k], r->velocity[k], r->moment_arm[k][c], &Q, NULL);
                if (erc)
                    rc = pl_fail(err, PL_EDATA, "EMG moment of %s: %s", muscle_names[k], emg_strerror(erc));
            }
            w->emg_q[j][i] = Q;
        }
        free(env);
        free(mvc);
    }
    free(lr);
    if (rc)
        emg_work_free(w);
    return rc;
}

void explore_emg_free(explore_emg_result *r)
{
    if (!r)
        return;
    for (size_t k = 0; k < r->nmuscle; k++) {
        free(r->m[k].emg_moment);
        free(r->m[k].model_moment);
    }
    free(r);
}

static int store_emg(sqlite3 *db, const explore_emg_opts *o, const compute_dyn_trial *ct, const explore_emg_result *res,
                     pl_err *err)
{
    sqlite3_stmt *st = NULL;
    int rc = prep(db, "sql/queries/explore_insert_emg.sql", &st, err);
    if (!rc)
        rc = db_begin(db, err);
    if (rc) {
        sqlite3_finalize(st);
        return rc;
    }
    char now[32];
    db_now(now, sizeof now);
    for (size_t k = 0; k < res->nmuscle && !rc; k++) {
        const explore_emg_muscle *m = &res->m[k];
        bind_i(st, ":trial_id", ct->trial_id);
        bind_t(st, ":muscle", m->muscle);
        bind_t(st, ":channel", m->channel);
        bind_t(st, ":coord", m->coord);
        bind_i(st, ":rms_window", (long long)res->window);
        bind_i(st, ":mvc_trial_id", o->mvc_trial_id ? o->mvc_trial_id : ct->trial_id);
        bind_d(st, ":mvc_max", m->mvc_max);
        bind_d(st, ":gain", res->gain);
        bind_t(st, ":muscle_set", ct->muscle_set);
        bind_i(st, ":frame_from", (long long)res->frame_from);
        bind_i(st, ":frame_to", (long long)res->frame_to);
        bind_d(st, ":pearson_r", m->pearson_r);
        bind_i(st, ":npair", (long long)m->npair);
        bind_t(st, ":param_hash", ct->param_hash);
        bind_t(st, ":pitchlab_version", pitchlab_version());
        bind_t(st, ":created_at", now);
        if (bind_blob(st, ":emg_moment", m->emg_moment, res->frames, 1) ||
            bind_blob(st, ":model_moment", m->model_moment, res->frames, 1))
            rc = pl_fail(err, PL_ENOMEM, "out of memory storing the EMG result");
        if (!rc)
            rc = step_insert(db, st, "storing emg_result", NULL, err);
    }
    if (!rc)
        rc = db_commit(db, err);
    if (rc)
        db_rollback(db);
    sqlite3_finalize(st);
    return rc;
}

/* Window and gain of the options or model_param. */
static int emg_settings(sqlite3 *db, size_t window_opt, double gain_opt, size_t *window, double *gain, pl_err *err)
{
    int rc = PL_OK;
    *window = window_opt;
    *gain = gain_opt;
    if (!*window) {
        double w;
        rc = param(db, "emg_rms_window", &w, err);
        if (!rc && !(w >= 1 && w == floor(w) && w < 1e9))
            rc = pl_fail(err, PL_EDATA, "model parameter emg_rms_window must be a whole number >= 1, not %g", w);
        if (!rc)
            *window = (size_t)w;
    }
    if (!rc && isnan(*gain))
        rc = param(db, "emg_marras_gain_n_per_cm2", gain, err);
    if (!rc && !(*gain > 0 && isfinite(*gain)))
        rc = pl_fail(err, PL_EUSAGE, "the Marras gain must be > 0, not %g", *gain);
    return rc;
}

int explore_emg(sqlite3 *db, const explore_emg_opts *o, explore_emg_result **out, pl_err *err)
{
    if (out)
        *out = NULL;
    if (!db || !o || !out)
        return pl_fail(err, PL_EUSAGE, "explore_emg: NULL argument");
    size_t window = 0;
    double gain = 0;
    int rc = emg_settings(db, o->window, o->gain, &window, &gain, err);
    if (!rc && o->mvc_trial_id && !row_exists(db, "SELECT 1 FROM trial WHERE id = ?1", NULL, o->mvc_trial_id))
        rc = pl_fail(err, PL_ENOTFOUND, "no MVC trial %lld", o->mvc_trial_id);
    compute_dyn_trial *ct = NULL;
    if (!rc)
        rc = load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    size_t i0 = 0, i1 = 0;
    if (!rc)
        rc = frame_range(ct, o->frame_from, o->frame_to, &i0, &i1, err);
    emg_work w;
    memset(&w, 0, sizeof w);
    if (!rc)
        rc = emg_compute(db, ct, o->map, o->mvc_trial_id, window, gain, i0, i1, &w, err);
    explore_emg_result *res = rc ? NULL : calloc(1, sizeof *res);
    if (!rc && !res)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the EMG result");
    if (!rc) {
        res->trial_id = ct->trial_id;
        res->frame_from = i0;
        res->frame_to = i1;
        res->frames = i1 - i0;
        res->window = window;
        res->gain = gain;
        for (size_t j = 0; j < w.nmuscle; j++) {
            explore_emg_muscle *m = &res->m[res->nmuscle++];
            size_t k = w.muscle[j];
            snprintf(m->muscle, sizeof m->muscle, "%s", muscle_names[k]);
            snprintf(m->channel, sizeof m->channel, "%s", w.channel[j]);
            snprintf(m->coord, sizeof m->coord, "%s", whatif_coord_name(muscle_coord[k]));
            m->mvc_max = w.mvc_max[j];
            m->emg_moment = w.emg_q[j];
            m->model_moment = w.model_q[j];
            w.emg_q[j] = w.model_q[j] = NULL;
            if (emg_pearson(m->emg_moment, m->model_moment, res->frames, &m->pearson_r, &m->npair))
                m->pearson_r = NAN;
        }
    }
    emg_work_free(&w);
    if (!rc && o->store)
        rc = store_emg(db, o, ct, res, err);
    compute_dyn_trial_free(ct);
    if (rc) {
        explore_emg_free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}

/* ---- calibrate ------------------------------------------------------------------------------- */

static int parse_fields(const char *text, int fields[3], pl_err *err)
{
    static const char *const names[3] = {"k1", "k2", "mu"};
    memset(fields, 0, 3 * sizeof *fields);
    for (const char *p = text;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        int f = -1;
        for (int k = 0; k < 3; k++)
            if (strlen(names[k]) == len && !strncmp(names[k], p, len))
                f = k;
        if (f < 0 || fields[f])
            return pl_fail(err, PL_EUSAGE, "--fields takes k1, k2 and mu, each once, not \"%.*s\"", (int)len, p);
        fields[f] = 1;
        if (!e)
            return PL_OK;
        p = e + 1;
    }
}

static double *law_field(dyn_muscle_law *law, int f)
{
    return f == CAL_K1 ? &law->k1 : f == CAL_K2 ? &law->k2 : &law->mu;
}

static int store_set(sqlite3 *db, const explore_cal_opts *o, const compute_dyn_trial *ct, size_t i0, size_t i1,
                     const char *free_list, double factor, double rtol, double atol, const cal_param *params,
                     const cal_report *rep,
                     const double *resid, size_t nresid, explore_cal_result *res, pl_err *err)
{
    static const char *const fnames[3] = {"k1", "k2", "mu"};
    sqlite3_stmt *ss = NULL, *sv = NULL;
    int rc = prep(db, "sql/queries/explore_insert_set.sql", &ss, err);
    if (!rc)
        rc = prep(db, "sql/queries/explore_insert_set_value.sql", &sv, err);
    if (!rc)
        rc = db_begin(db, err);
    if (!rc) {
        char now[32], desc[160];
        db_now(now, sizeof now);
        snprintf(desc, sizeof desc, "pitchlab calibrate on trial %lld (%s)", ct->trial_id,
                 o->target_emg ? "EMG-based moments" : "measured motion");
        bind_t(ss, ":name", o->name);
        bind_t(ss, ":description", desc);
        bind_t(ss, ":target", o->target_emg ? "emg" : "motion");
        bind_i(ss, ":trial_id", ct->trial_id);
        bind_i(ss, ":frame_from", (long long)i0);
        bind_i(ss, ":frame_to", (long long)i1);
        bind_t(ss, ":free_coords", o->target_emg ? NULL : free_list);
        bind_t(ss, ":start_set", ct->muscle_set);
        bind_d(ss, ":bound_factor", factor);
        bind_i(ss, ":nresid", (long long)rep->nresid);
        bind_i(ss, ":dof", (long long)rep->dof);
        bind_d(ss, ":rms", rep->rms);
        bind_d(ss, ":sigma", rep->sigma);
        bind_d(ss, ":initial_cost", rep->initial_cost);
        bind_d(ss, ":cost", rep->cost);
        bind_i(ss, ":iterations", (long long)rep->iterations);
        bind_i(ss, ":max_iter", (long long)rep->opts.max_iter);
        bind_d(ss, ":xtol", rep->opts.xtol);
        bind_d(ss, ":gtol", rep->opts.gtol);
        bind_d(ss, ":ftol", rep->opts.ftol);
        bind_d(ss, ":rtol", o->target_emg ? NAN : rtol);
        bind_d(ss, ":atol", o->target_emg ? NAN : atol);
        bind_t(ss, ":param_hash", ct->param_hash);
        bind_t(ss, ":pitchlab_version", pitchlab_version());
        bind_t(ss, ":created_at", now);
        if (bind_blob(ss, ":residuals", resid, nresid, 1))
            rc = pl_fail(err, PL_ENOMEM, "out of memory storing the muscle set");
        if (!rc)
            rc = step_insert(db, ss, "storing muscle_param_set", &res->set_id, err);
        for (long ph = -1; ph < (long)o->nswitch && !rc; ph++) {
            for (size_t k = 0; k < NM && !rc; k++) {
                int any = 0;
                for (size_t j = 0; j < rep->nparam; j++)
                    if (params[j].muscle == k && params[j].phase == (int)ph) {
                        char nm[16];
                        any = 1;
                        snprintf(nm, sizeof nm, ":%s", fnames[params[j].field]);
                        bind_d(sv, nm, rep->value[j]);
                        snprintf(nm, sizeof nm, ":%s_se", fnames[params[j].field]);
                        bind_d(sv, nm, rep->se[j]);
                        snprintf(nm, sizeof nm, ":%s_at_bound", fnames[params[j].field]);
                        bind_i(sv, nm, rep->at_bound[j] != 0);
                    }
                if (!any) {
                    sqlite3_clear_bindings(sv);
                    continue;
                }
                bind_i(sv, ":set_id", res->set_id);
                bind_t(sv, ":muscle", muscle_names[k]);
                bind_i(sv, ":phase", ph + 1);
                bind_t(sv, ":phase_switch", ph >= 0 ? o->switches[ph] : NULL);
                rc = step_insert(db, sv, "storing muscle_param_value", NULL, err);
            }
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc) {
            db_rollback(db);
            res->set_id = 0;
        }
    }
    sqlite3_finalize(ss);
    sqlite3_finalize(sv);
    return rc;
}

int explore_calibrate(sqlite3 *db, const explore_cal_opts *o, explore_cal_result **out, pl_err *err)
{
    static const char *const fnames[3] = {"k1", "k2", "mu"};
    if (out)
        *out = NULL;
    if (!db || !o || !out)
        return pl_fail(err, PL_EUSAGE, "explore_calibrate: NULL argument");
    if (!o->name || !o->name[0])
        return pl_fail(err, PL_EUSAGE, "calibrate needs --name SET for the fitted muscle set");
    if (row_exists(db, "SELECT 1 FROM muscle_param_set WHERE name = ?1", o->name, 0))
        return pl_fail(err, PL_EUSAGE, "a muscle set named \"%s\" is stored already (choose another --name)", o->name);
    unsigned char mmask[NM];
    size_t nmus = 0;
    int fields[3];
    int rc = parse_muscles(o->muscles ? o->muscles : "biceps,triceps", mmask, &nmus, err);
    if (!rc)
        rc = parse_fields(o->fields ? o->fields : "k1,mu", fields, err);
    const double factor = o->bound_factor > 0 ? o->bound_factor : 100.0;
    if (!rc && !(factor > 1 && isfinite(factor)))
        rc = pl_fail(err, PL_EUSAGE, "--bound-factor must be > 1, not %g", o->bound_factor);
    const size_t nparam = rc ? 0 : nmus * (size_t)(fields[0] + fields[1] + fields[2]);
    if (!rc && nparam > CAL_MAX_PARAMS)
        rc = pl_fail(err, PL_EUSAGE, "%zu constants to fit: at most %d", nparam, CAL_MAX_PARAMS);
    sim_setup *s = rc ? NULL : calloc(1, sizeof *s);
    if (!rc && !s)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
    const char *free_list = o->free_coords ? o->free_coords : "elbow_flexion";
    double rtol = 0, atol = 0;
    parsed_switch ps[EXPLORE_MAX_SWITCHES];
    if (!rc && (o->nswitch > EXPLORE_MAX_SWITCHES || (o->nswitch && !o->switches)))
        rc = pl_fail(err, PL_EUSAGE, "at most %d --switch options", EXPLORE_MAX_SWITCHES);
    if (!rc && !o->target_emg) {
        rc = sim_options(free_list, NULL, 0.0, o->switches, o->nswitch, s, ps, err);
        if (!rc)
            rc = tolerances(db, o->rtol, o->atol, &rtol, &atol, err);
    }
    for (size_t k = 0; !rc && o->target_emg && k < o->nswitch; k++)
        rc = parse_switch(o->switches[k], &ps[k], err);
    size_t window = 0;
    double gain = 0;
    if (!rc && o->target_emg)
        rc = emg_settings(db, o->window, NAN, &window, &gain, err);
    compute_dyn_trial *ct = NULL;
    if (!rc)
        rc = load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    size_t i0 = 0, i1 = 0;
    if (!rc)
        rc = frame_range(ct, o->frame_from, o->frame_to, &i0, &i1, err);
    if (!rc)
        rc = range_valid(ct, i0, i1, err);
    const size_t nf = i1 - i0;
    if (!rc && nf < 3)
        rc = pl_fail(err, PL_EUSAGE, "a calibration needs at least 3 frames, not %zu", nf);
    explore_cal_result *res = rc ? NULL : calloc(1, sizeof *res);
    if (!rc && !res)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
    if (!rc)
        rc = setup_sim(db, ct, ps, o->nswitch, 0.0, rtol, atol, DYN_FWD_RK8PD, 0, s, err);
    cal_param params[CAL_MAX_PARAMS];
    size_t np = 0;
    /* The base laws, then each switch's law of a fitted muscle (phase s). */
    for (long ph = -1; ph < (long)o->nswitch && !rc; ph++)
        for (size_t k = 0; k < NM && !rc; k++)
            for (int f = 0; f < 3 && !rc; f++) {
                if (!mmask[k] || !fields[f] || (ph >= 0 && s->sw[ph].muscle != k))
                    continue;
                if (np == CAL_MAX_PARAMS) {
                    rc = pl_fail(err, PL_EUSAGE, "more than %d constants to fit", CAL_MAX_PARAMS);
                    break;
                }
                dyn_muscle_law *law = ph < 0 ? &ct->model.muscle[k].law : &s->sw[ph].law;
                double init = *law_field(law, f);
                if (!(init > 0))
                    rc = pl_fail(err, PL_EDATA, "%s.%s starts at %g: its bounds are relative to it, so it must be > 0",
                                 muscle_names[k], fnames[f], init);
                params[np] = (cal_param){.muscle = k, .field = f, .phase = (int)ph, .lower = init / factor,
                                         .upper = init * factor, .initial = init};
                if (ph < 0)
                    snprintf(res->param[np], sizeof res->param[np], "%s.%s", muscle_names[k], fnames[f]);
                else
                    snprintf(res->param[np], sizeof res->param[np], "%s.%s@%ld", muscle_names[k], fnames[f], ph + 1);
                res->initial[np] = init;
                np++;
            }
    cal_opts co = {.max_iter = o->max_iter ? o->max_iter : 100, .xtol = 1e-8, .gtol = 1e-8, .ftol = 1e-10,
                   .fd_step = 1e-4};
    cal_report rep;
    memset(&rep, 0, sizeof rep);
    double *resid = NULL, *t = NULL;
    size_t nresid = 0;
    emg_work w;
    memset(&w, 0, sizeof w);
    if (!rc) {
        t = malloc(nf * sizeof *t);
        if (!t)
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
        for (size_t j = 0; t && j < nf; j++)
            t[j] = (double)(i0 + j) / ct->rate;
    }
    if (!rc && !o->target_emg) {
        s->cfg.qdot0 = &ct->qd[i0 * NQ];
        nresid = (nf - 1) * s->nfree;
        if (!rc && !(resid = malloc(nresid * sizeof *resid)))
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
        if (!rc) {
            int crc = cal_fit_motion(&ct->model, &s->cfg, t, nf, &ct->q[i0 * NQ], params, np, NULL, &co, &rep, NULL,
                                     NULL, resid);
            if (crc == CAL_ENOCONV)
                rc = pl_fail(err, PL_EDATA, "the calibration did not converge in %zu iterations (cost %g -> %g): "
                             "nothing stored", rep.iterations, rep.initial_cost, rep.cost);
            else if (crc == CAL_ESIM)
                rc = pl_fail(err, PL_EDATA, "the calibration's simulation failed: %s: nothing stored",
                             sim_strerror(rep.sim_status));
            else if (crc)
                rc = pl_fail(err, PL_EDATA, "calibration: %s", cal_strerror(crc));
        }
    } else if (!rc) {
        rc = emg_compute(db, ct, o->map, o->mvc_trial_id, window, gain, i0, i1, &w, err);
        cal_target targets[NM];
        size_t nt = 0;
        for (size_t j = 0; j < w.nmuscle && !rc; j++)
            if (mmask[w.muscle[j]])
                targets[nt++] = (cal_target){.muscle = w.muscle[j], .coord = muscle_coord[w.muscle[j]]};
        for (size_t k = 0; k < NM && !rc; k++) {
            int mapped = 0;
            for (size_t j = 0; j < nt; j++)
                mapped = mapped || targets[j].muscle == k;
            if (mmask[k] && !mapped)
                rc = pl_fail(err, PL_EUSAGE, "muscle %s has no EMG channel (--map %s=CHANNEL)", muscle_names[k],
                             muscle_names[k]);
        }
        double *vals = rc ? NULL : malloc(nf * (nt ? nt : 1) * sizeof *vals);
        double *qq = rc ? NULL : malloc(nf * NQ * sizeof *qq), *qv = rc ? NULL : malloc(nf * NQ * sizeof *qv);
        nresid = nf * nt;
        if (!rc && (!vals || !qq || !qv || !(resid = malloc((nresid ? nresid : 1) * sizeof *resid))))
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
        if (!rc) {
            for (size_t i = 0; i < nf; i++) {
                size_t c = 0;
                for (size_t j = 0; j < w.nmuscle; j++)
                    if (mmask[w.muscle[j]])
                        vals[i * nt + c++] = w.emg_q[j][i];
            }
            memcpy(qq, &ct->q[i0 * NQ], nf * NQ * sizeof *qq);
            memcpy(qv, &ct->qd[i0 * NQ], nf * NQ * sizeof *qv);
            int crc = cal_fit_moments(&ct->model, qq, qv, nf, targets, nt, vals, s->sw, o->nswitch, params, np, NULL,
                                      &co, &rep, NULL, NULL, resid);
            if (crc == CAL_ENOCONV)
                rc = pl_fail(err, PL_EDATA, "the calibration did not converge in %zu iterations (cost %g -> %g): "
                             "nothing stored", rep.iterations, rep.initial_cost, rep.cost);
            else if (crc)
                rc = pl_fail(err, PL_EDATA, "calibration: %s", cal_strerror(crc));
        }
        free(vals);
        free(qq);
        free(qv);
    }
    emg_work_free(&w);
    if (!rc) {
        res->nparam = np;
        for (size_t j = 0; j < np; j++) {
            res->value[j] = rep.value[j];
            res->se[j] = rep.se[j];
            res->at_bound[j] = rep.at_bound[j];
        }
        res->rms = rep.rms;
        res->initial_cost = rep.initial_cost;
        res->cost = rep.cost;
        res->iterations = rep.iterations;
        res->nresid = rep.nresid;
        rc = store_set(db, o, ct, i0, i1, free_list, factor, rtol, atol, params, &rep, resid, nresid, res, err);
    }
    free(resid);
    free(t);
    free(s);
    compute_dyn_trial_free(ct);
    if (rc) {
        free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}
