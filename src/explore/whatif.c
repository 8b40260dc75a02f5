/* whatif.c - `pitchlab whatif`: the trial's inverse dynamics re-run with changes (explore.h,
 * whatif.h; MODEL.md 10; schema/006_explorer.sql whatif_scenario, whatif_peak).
 *
 * The changes of sim/whatif.h's language are applied to copies of the arm and of the
 * kinematics (angle changes within the joint ranges of model_param), both runs go through
 * the Lagrange engine, and the peaks of baseline and changed moments are compared; a saved
 * scenario is stored in one transaction. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/version.h"
#include "explore/explore_int.h"

#define MAX_PEAKS (NQ * (2 + NM))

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
    stage_sql *qt = NULL;
    int rc = explore_sql_open(db, EXPLORE_Q(EXPLORE_Q_INSERT_SCENARIO) | EXPLORE_Q(EXPLORE_Q_INSERT_PEAK), &qt, err);
    sqlite3_stmt *sc = stage_sql_get(qt, EXPLORE_Q_INSERT_SCENARIO), *pk = stage_sql_get(qt, EXPLORE_Q_INSERT_PEAK);
    if (!rc)
        rc = db_begin(db, err);
    if (!rc) {
        char now[32];
        db_now(now, sizeof now);
        stage_bind_text(sc, ":name", o->save_name);
        stage_bind_int(sc, ":trial_id", ct->trial_id);
        stage_bind_text(sc, ":changes", changes);
        stage_bind_text(sc, ":angle_window", res->cycle_window ? "cycle" : "constant");
        stage_bind_real(sc, ":ramp_s", res->cycle_window ? res->ramp_s : NAN);
        stage_bind_text(sc, ":muscle_set", ct->muscle_set);
        stage_bind_int(sc, ":frame_from", (long long)res->frame_from);
        stage_bind_int(sc, ":frame_to", (long long)res->frame_to);
        stage_bind_text(sc, ":param_hash", ct->param_hash);
        stage_bind_text(sc, ":pitchlab_version", pitchlab_version());
        stage_bind_text(sc, ":created_at", now);
        rc = stage_step(db, sc, "storing whatif_scenario", &res->scenario_id, err);
        for (size_t k = 0; k < res->npeak && !rc; k++) {
            const explore_whatif_peak *p = &res->peaks[k];
            stage_bind_int(pk, ":scenario_id", res->scenario_id);
            stage_bind_text(pk, ":quantity", p->quantity);
            stage_bind_real(pk, ":baseline", p->baseline);
            stage_bind_real(pk, ":changed", p->changed);
            if (isfinite(p->baseline))
                stage_bind_int(pk, ":baseline_frame", (long long)p->baseline_frame);
            if (isfinite(p->changed))
                stage_bind_int(pk, ":changed_frame", (long long)p->changed_frame);
            rc = stage_step(db, pk, "storing whatif_peak", NULL, err);
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc) {
            db_rollback(db);
            res->scenario_id = 0;
        }
    }
    stage_sql_close(qt);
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
    sim_whatif_change ch[EXPLORE_MAX_CHANGES];
    for (size_t i = 0; i < o->nchange; i++) {
        size_t pos = 0;
        int wrc = o->changes[i] ? sim_whatif_parse(o->changes[i], &ch[i], &pos) : SIM_WHATIF_EINVAL;
        if (wrc)
            return pl_fail(err, PL_EUSAGE, "change \"%s\": %s at position %zu", o->changes[i] ? o->changes[i] : "",
                           sim_whatif_strerror(wrc), pos);
    }
    if (o->save_name && (!o->save_name[0] ||
                         explore_row_exists(db, "SELECT 1 FROM whatif_scenario WHERE name = ?1", o->save_name, 0)))
        return pl_fail(err, PL_EUSAGE, "--save: %s", o->save_name[0] ? "a scenario of that name is stored already"
                                                                      : "the scenario needs a name");
    compute_dyn_trial *ct;
    int rc = explore_load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    if (rc)
        return rc;
    stage_params *pp = NULL;
    rc = stage_params_open(db, &pp, err);
    if (rc) {
        compute_dyn_trial_free(ct);
        return rc;
    }
    const size_t n = ct->nframes;
    explore_whatif_result *res = calloc(1, sizeof *res);
    double *t = malloc(n * sizeof *t);
    double *q = malloc(n * NQ * sizeof *q), *qd = malloc(n * NQ * sizeof *qd), *qdd = malloc(n * NQ * sizeof *qdd);
    dyn_lagrange_result *base = NULL, *chg = NULL;
    sim_whatif_peak *rows = malloc(MAX_PEAKS * sizeof *rows);
    if (!res || !t || !q || !qd || !qdd || !rows)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the what-if of trial %lld", o->trial_id);
    dyn_model_arm_param arm = ct->arm;
    dyn_model m2;
    for (size_t i = 0; i < o->nchange && !rc; i++) {
        int wrc = sim_whatif_apply_param(&ch[i], &arm);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "change \"%s\": %s", o->changes[i], sim_whatif_strerror(wrc));
    }
    if (!rc) {
        int mrc = dyn_model_arm_build(&arm, &m2);
        if (mrc)
            rc = pl_fail(err, PL_EDATA, "the changed arm: %s", dyn_model_strerror(mrc));
    }
    sim_whatif_window w;
    memset(&w, 0, sizeof w);
    if (!rc) {
        for (size_t i = 0; i < n; i++)
            t[i] = (double)i / ct->rate;
        memcpy(q, ct->q, n * NQ * sizeof *q);
        memcpy(qd, ct->qd, n * NQ * sizeof *qd);
        memcpy(qdd, ct->qdd, n * NQ * sizeof *qdd);
        res->trial_id = ct->trial_id;
        rc = explore_frame_range(ct, 0, 0, &res->frame_from, &res->frame_to, err);
    }
    if (!rc && ct->have_events) {
        rc = stage_param(pp, "whatif_ramp_s", &res->ramp_s, err);
        int wrc = rc ? 0 : sim_whatif_window_cycle(t[ct->ev_frame[EV_FC]], t[ct->ev_frame[EV_MIR]], res->ramp_s, &w);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "the what-if window: %s (whatif_ramp_s = %g)", sim_whatif_strerror(wrc),
                         res->ramp_s);
        res->cycle_window = 1;
    } else {
        w.constant = 1;
    }
    for (size_t i = 0; i < o->nchange && !rc; i++) {
        int wrc = sim_whatif_apply_motion(&ch[i], &w, t, n, NQ, q, qd, qdd);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "change \"%s\": %s", o->changes[i], sim_whatif_strerror(wrc));
    }
    /* Every changed angle stays within its joint's range (model_param joint_range_*).  A
     * velocity change moves its angle by the integral of the change, which the check leaves
     * alone: the dissertation's +500 deg/s internal-rotation scenario (MODEL.md 10) turns the
     * arm about 135 deg further over the cycle, beyond any anatomical range. */
    for (size_t i = 0; i < o->nchange && !rc; i++) {
        if (ch[i].target != SIM_WHATIF_ANGLE)
            continue;
        const char *cn = sim_whatif_coord_name(ch[i].coord);
        char lo_name[96], hi_name[96];
        snprintf(lo_name, sizeof lo_name, "joint_range_%s_min_deg", cn);
        snprintf(hi_name, sizeof hi_name, "joint_range_%s_max_deg", cn);
        double lo, hi, x = NAN;
        size_t f = 0;
        rc = stage_param(pp, lo_name, &lo, err);
        if (!rc)
            rc = stage_param(pp, hi_name, &hi, err);
        int wrc = rc ? 0 : sim_whatif_check_range(q, ct->valid, n, NQ, ch[i].coord, lo * DEG, hi * DEG, &f, &x);
        if (wrc == SIM_WHATIF_EVALUE)
            rc = pl_fail(err, PL_EUSAGE, "change \"%s\" takes %s to %.4g deg at frame %zu (measured %.4g deg), outside "
                         "the joint's range %g..%g deg (model_param %s, %s)", o->changes[i], cn, x / DEG, f,
                         ct->q[f * NQ + ch[i].coord] / DEG, lo, hi, lo_name, hi_name);
        else if (wrc)
            rc = pl_fail(err, PL_EDATA, "%s, %s: %s", lo_name, hi_name, sim_whatif_strerror(wrc));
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
        explore_run_inverse(&ct->model, ct->ball_release, ct->q, ct->qd, ct->qdd, ct->valid, 0, i1, base);
        explore_run_inverse(&m2, ct->ball_release, q, qd, qdd, ct->valid, 0, i1, chg);
        int wrc = sim_whatif_peaks(&ct->model, base, chg, i1, i0, i1, rows, MAX_PEAKS, &nrows);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "what-if peaks: %s", sim_whatif_strerror(wrc));
    }
    if (!rc && !(res->peaks = calloc(nrows ? nrows : 1, sizeof *res->peaks)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the what-if peaks");
    for (size_t k = 0; k < nrows && !rc; k++) {
        explore_whatif_peak *p = &res->peaks[k];
        int wrc = sim_whatif_peak_name(&ct->model, &rows[k], p->quantity, sizeof p->quantity);
        if (wrc)
            rc = pl_fail(err, PL_EDATA, "what-if peak name: %s", sim_whatif_strerror(wrc));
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
    stage_params_close(pp);
    if (rc) {
        explore_whatif_free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}
