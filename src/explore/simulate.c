/* simulate.c - `pitchlab simulate`: forward simulation of a stored trial (explore.h,
 * simulate.h; MODEL.md 8; schema/006_explorer.sql simulation, simulation_coord).
 *
 * The trial's arm runs through sim/simulate.h with the free coordinates integrated from the
 * first frame of the range, locked ones held and the rest prescribed by the kinematics; the
 * run and its comparison with the measured motion are stored in one transaction. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/version.h"
#include "explore/explore_int.h"

/* "COORD>VALUE[deg|rad]:MUSCLE.PROP OP VALUE[unit]" (or "<" for a falling threshold). */
int explore_parse_switch(const char *text, explore_switch *s, pl_err *err)
{
    const char *colon = text ? strchr(text, ':') : NULL;
    const char *cmp = text ? strpbrk(text, "<>") : NULL;
    if (!colon || !cmp || cmp > colon)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": expected COORD>VALUE:MUSCLE.PROPERTY OP VALUE, e.g. "
                       "'elbow_flexion>2.3:biceps.stiffness*=2'", text ? text : "");
    if (!explore_coord_index(text, (size_t)(cmp - text), &s->coord))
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
    int wrc = sim_whatif_parse(colon + 1, &s->change, &pos);
    if (wrc)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": %s at position %zu of \"%s\"", text, sim_whatif_strerror(wrc), pos,
                       colon + 1);
    if (s->change.target != SIM_WHATIF_MUSCLE)
        return pl_fail(err, PL_EUSAGE, "--switch \"%s\": a switch changes a muscle property (MUSCLE.stiffness, "
                       ".damping or .rest_length)", text);
    return PL_OK;
}

static int parse_stepper(const char *name, int *stepper, pl_err *err)
{
    static const char *const names[4] = {"rk8pd", "rkf45", "rkck", "msadams"};
    static const int codes[4] = {DYN_FORWARD_RK8PD, DYN_FORWARD_RKF45, DYN_FORWARD_RKCK, DYN_FORWARD_MSADAMS};
    for (int k = 0; k < 4; k++)
        if (!strcmp(name ? name : "rk8pd", names[k])) {
            *stepper = codes[k];
            return PL_OK;
        }
    return pl_fail(err, PL_EUSAGE, "--stepper takes rk8pd, rkf45, rkck or msadams, not \"%s\"", name);
}

/* Tolerances of the options or model_param, checked. */
int explore_tolerances(const stage_params *pp, double rtol, double atol, double *r, double *a, pl_err *err)
{
    int rc = PL_OK;
    *r = rtol;
    *a = atol;
    if (isnan(*r))
        rc = stage_param(pp, "sim_rtol", r, err);
    if (!rc && isnan(*a))
        rc = stage_param(pp, "sim_atol", a, err);
    if (!rc && (!(*r >= 0) || !(*a >= 0) || !isfinite(*r) || !isfinite(*a) || (*r == 0 && *a == 0)))
        rc = pl_fail(err, PL_EUSAGE, "--rtol and --atol must be >= 0 and not both 0 (%g, %g)", *r, *a);
    return rc;
}

int explore_setup_sim(const stage_params *pp, const compute_dyn_trial *ct, const explore_switch *ps, size_t nswitch,
                      double load_kg, double rtol, double atol, int stepper, size_t max_steps, explore_sim_setup *s,
                      pl_err *err)
{
    for (size_t k = 0; k < nswitch; k++) {
        dyn_model_arm_param a = ct->arm;
        int wrc = sim_whatif_apply_param(&ps[k].change, &a);
        if (wrc)
            return pl_fail(err, PL_EUSAGE, "--switch %zu: %s", k + 1, sim_whatif_strerror(wrc));
        s->sw[k].muscle = ps[k].change.muscle;
        s->sw[k].coord = ps[k].coord;
        s->sw[k].threshold = ps[k].threshold;
        s->sw[k].rising = ps[k].rising;
        s->sw[k].law = a.muscle[ps[k].change.muscle].law;
    }
    double max_speed;
    int rc = stage_param(pp, "sim_max_speed_rad_s", &max_speed, err);
    if (rc)
        return rc;
    sim_simulate_config *c = &s->cfg;
    memset(c, 0, sizeof *c);
    c->free_mask = s->free_mask;
    c->locked_mask = s->nlocked ? s->locked_mask : NULL;
    /* The hand-held load takes the ball's place at the hand's end for the whole run. */
    c->load_body = DYN_MODEL_ARM_BALL;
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
static int set_switches(const stage_sql *q, const compute_dyn_trial *ct, explore_sim_setup *s, pl_err *err)
{
    if (!strcmp(ct->muscle_set, "default"))
        return PL_OK;
    sqlite3_stmt *st = stage_sql_get(q, EXPLORE_Q_SET_SWITCHES);
    int rc = PL_OK;
    sqlite3_bind_text(st, 1, ct->muscle_set, -1, SQLITE_TRANSIENT);
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        const char *text = (const char *)sqlite3_column_text(st, 1);
        explore_switch ps;
        if (s->cfg.nswitch == EXPLORE_MAX_SWITCHES) {
            rc = pl_fail(err, PL_EUSAGE, "muscle set \"%s\" and --switch give more than %d switches", ct->muscle_set,
                         EXPLORE_MAX_SWITCHES);
            break;
        }
        rc = explore_parse_switch(text, &ps, err);
        dyn_model_arm_param a = ct->arm;
        if (!rc && sim_whatif_apply_param(&ps.change, &a))
            rc = pl_fail(err, PL_EDATA, "muscle set \"%s\": switch \"%s\" cannot be applied", ct->muscle_set, text);
        if (rc)
            break;
        sim_simulate_switch *w = &s->sw[s->cfg.nswitch++];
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
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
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
        if (!eq || !explore_coord_index(p, (size_t)(eq - p), &k) || len - (size_t)(eq - p) - 1 >= sizeof num)
            return pl_fail(err, PL_EUSAGE, "%s takes COORD=VALUE,... with a known coordinate, not \"%.*s\"", opt,
                           (int)len, p);
        memcpy(num, eq + 1, len - (size_t)(eq - p) - 1);
        num[len - (size_t)(eq - p) - 1] = '\0';
        char *end;
        double x = strtod(num, &end);
        int trans = k < DYN_MODEL_ARM_TRUNK_TILT;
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

void explore_simulate_free(explore_simulate_result *r)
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

static int store_sim(sqlite3 *db, const stage_sql *q, const explore_simulate_opts *o, const compute_dyn_trial *ct,
                     const explore_sim_setup *s, explore_simulate_result *res, pl_err *err)
{
    char locked[512] = "", sw[2048] = "";
    for (size_t k = 0; k < NQ; k++)
        if (s->locked_mask[k]) {
            size_t l = strlen(locked);
            snprintf(locked + l, sizeof locked - l, "%s%s", l ? "," : "", sim_whatif_coord_name(k));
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
    sqlite3_stmt *si = stage_sql_get(q, EXPLORE_Q_INSERT_SIM), *sc = stage_sql_get(q, EXPLORE_Q_INSERT_SIM_COORD);
    int rc = db_begin(db, err);
    if (!rc) {
        char now[32];
        db_now(now, sizeof now);
        stage_bind_int(si, ":trial_id", ct->trial_id);
        stage_bind_text(si, ":free_coords", free_list);
        stage_bind_text(si, ":locked_coords", locked[0] ? locked : NULL);
        stage_bind_real(si, ":load_mass_kg", s->cfg.load_mass);
        char initial[400];
        snprintf(initial, sizeof initial, "first frame: q and qd of the kinematics%s%s%s%s",
                 o->initial_q ? "; q0 " : "", o->initial_q ? o->initial_q : "", o->initial_qdot ? "; qdot0 " : "",
                 o->initial_qdot ? o->initial_qdot : "");
        stage_bind_text(si, ":initial", initial);
        stage_bind_text(si, ":muscle_set", ct->muscle_set);
        stage_bind_text(si, ":switches", sw[0] ? sw : NULL);
        stage_bind_text(si, ":stepper", steppers[s->cfg.ode.stepper]);
        stage_bind_real(si, ":rtol", s->cfg.ode.epsrel);
        stage_bind_real(si, ":atol", s->cfg.ode.epsabs);
        stage_bind_real(si, ":h0", s->cfg.ode.h0);
        stage_bind_int(si, ":max_steps", (long long)s->cfg.ode.max_steps);
        stage_bind_int(si, ":frame_from", (long long)res->frame_from);
        stage_bind_int(si, ":frame_to", (long long)res->frame_to);
        stage_bind_int(si, ":frames", (long long)res->frames);
        stage_bind_text(si, ":param_hash", ct->param_hash);
        stage_bind_text(si, ":pitchlab_version", pitchlab_version());
        stage_bind_text(si, ":created_at", now);
        if (explore_bind_blob(si, ":time_s", res->time, res->frames, 1))
            rc = pl_fail(err, PL_ENOMEM, "out of memory storing the simulation");
        if (!rc)
            rc = stage_step(db, si, "storing simulation", &res->simulation_id, err);
        for (size_t k = 0; k < res->ncoord && !rc; k++) {
            const explore_simulate_coord *c = &res->coord[k];
            stage_bind_int(sc, ":simulation_id", res->simulation_id);
            stage_bind_text(sc, ":coord", c->name);
            stage_bind_real(sc, ":pearson_r", c->pearson_r);
            stage_bind_real(sc, ":rms", c->rms);
            if (explore_bind_blob(sc, ":simulated", c->simulated, res->frames, 1) ||
                explore_bind_blob(sc, ":measured", c->measured, res->frames, 1))
                rc = pl_fail(err, PL_ENOMEM, "out of memory storing the simulation");
            if (!rc)
                rc = stage_step(db, sc, "storing simulation_coord", NULL, err);
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc) {
            db_rollback(db);
            res->simulation_id = 0;
        }
    }
    return rc;
}

/* Options of simulate (and calibrate's motion target) that need no trial. */
int explore_simulate_options(const char *free_coords, const char *locked_coords, double load_kg,
                        const char *const *switches, size_t nswitch, explore_sim_setup *s, explore_switch *ps,
                        pl_err *err)
{
    memset(s, 0, sizeof *s);
    if (!free_coords || !free_coords[0])
        return pl_fail(err, PL_EUSAGE, "--free needs at least one coordinate, e.g. elbow_flexion");
    int rc = explore_parse_coords(free_coords, "--free", s->free_mask, &s->nfree, err);
    if (!rc)
        rc = explore_parse_coords(locked_coords, "--lock", s->locked_mask, &s->nlocked, err);
    for (size_t k = 0; k < NQ && !rc; k++)
        if (s->free_mask[k] && s->locked_mask[k])
            rc = pl_fail(err, PL_EUSAGE, "coordinate %s is both free and locked", sim_whatif_coord_name(k));
    if (!rc && (!(load_kg >= 0) || !isfinite(load_kg)))
        rc = pl_fail(err, PL_EUSAGE, "the hand-held mass must be >= 0 kg, not %g", load_kg);
    if (!rc && nswitch > EXPLORE_MAX_SWITCHES)
        rc = pl_fail(err, PL_EUSAGE, "at most %d --switch options", EXPLORE_MAX_SWITCHES);
    for (size_t k = 0; k < nswitch && !rc; k++)
        rc = explore_parse_switch(switches[k], &ps[k], err);
    return rc;
}

/* A sim_simulate_run failure as a one-line error. */
static int sim_failure(int src, const sim_simulate_report *rep, const double *t, size_t i0, pl_err *err)
{
    if (src == SIM_SIMULATE_EDIVERGE || src == SIM_SIMULATE_ESINGULAR || src == SIM_SIMULATE_EMODEL) {
        size_t f = rep->nframe_done;
        return pl_fail(err, PL_EDATA, "the simulation diverged after frame %zu (t = %.4f s): %s (%s); nothing stored",
                       i0 + (f ? f - 1 : 0), t[f ? f - 1 : 0], sim_simulate_strerror(src),
                       rep->forward_status ? dyn_forward_strerror(rep->forward_status) : "no driver error");
    }
    return pl_fail(err, src == SIM_SIMULATE_ETIME ? PL_EUSAGE : PL_EDATA, "simulation: %s", sim_simulate_strerror(src));
}

int explore_simulate(sqlite3 *db, const explore_simulate_opts *o, explore_simulate_result **out, pl_err *err)
{
    if (out)
        *out = NULL;
    if (!db || !o || !out || (o->nswitch && !o->switches))
        return pl_fail(err, PL_EUSAGE, "explore_simulate: NULL argument");
    explore_sim_setup *s = calloc(1, sizeof *s);
    if (!s)
        return pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
    explore_switch ps[EXPLORE_MAX_SWITCHES];
    int stepper = 0;
    double rtol = 0, atol = 0;
    int rc = explore_simulate_options(o->free_coords, o->locked_coords, o->load_mass_kg, o->switches, o->nswitch, s, ps,
                                 err);
    if (!rc)
        rc = parse_stepper(o->stepper, &stepper, err);
    stage_params *pp = NULL;
    stage_sql *q = NULL;
    if (!rc)
        rc = stage_params_open(db, &pp, err);
    unsigned which = EXPLORE_Q(EXPLORE_Q_SET_SWITCHES);
    if (o->store)
        which |= EXPLORE_Q(EXPLORE_Q_INSERT_SIM) | EXPLORE_Q(EXPLORE_Q_INSERT_SIM_COORD);
    if (!rc)
        rc = explore_sql_open(db, which, &q, err);
    if (!rc)
        rc = explore_tolerances(pp, o->rtol, o->atol, &rtol, &atol, err);
    compute_dyn_trial *ct = NULL;
    if (!rc)
        rc = explore_load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    if (!rc)
        rc = explore_setup_sim(pp, ct, ps, o->nswitch, o->load_mass_kg, rtol, atol, stepper, o->max_steps, s, err);
    if (!rc)
        rc = set_switches(q, ct, s, err);
    size_t i0 = 0, i1 = 0;
    if (!rc)
        rc = explore_frame_range(ct, o->frame_from, o->frame_to, &i0, &i1, err);
    if (!rc)
        rc = explore_range_valid(ct, i0, i1, err);
    const size_t nf = i1 - i0;
    if (!rc && nf < 3)
        rc = pl_fail(err, PL_EUSAGE, "a simulation needs at least 3 frames, not %zu", nf);
    explore_simulate_result *res = rc ? NULL : calloc(1, sizeof *res);
    double *qs = rc ? NULL : malloc(nf * NQ * sizeof *qs), *qv = rc ? NULL : malloc(nf * NQ * sizeof *qv);
    if (!rc && (!res || !qs || !qv))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
    if (!rc && !(res->time = malloc(nf * sizeof *res->time)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the simulation");
    sim_simulate_report rep;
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
        int src = sim_simulate_run(&ct->model, &s->cfg, res->time, nf, &ct->q[i0 * NQ], qs, qv, &rep);
        if (src)
            rc = sim_failure(src, &rep, res->time, i0, err);
    }
    for (size_t k = 0; k < NQ && !rc; k++) {
        if (!s->free_mask[k])
            continue;
        explore_simulate_coord *c = &res->coord[res->ncoord++];
        snprintf(c->name, sizeof c->name, "%s", sim_whatif_coord_name(k));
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
        rc = store_sim(db, q, o, ct, s, res, err);
    free(qs);
    free(qv);
    free(s);
    compute_dyn_trial_free(ct);
    stage_sql_close(q);
    stage_params_close(pp);
    if (rc) {
        explore_simulate_free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}
