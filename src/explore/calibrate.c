/* calibrate.c - `pitchlab calibrate`: muscle constants fitted to a trial and stored as a
 * named muscle_param_set (explore.h, calibrate.h; MODEL.md 8; schema/006_explorer.sql
 * muscle_param_set, muscle_param_value).
 *
 * The target is the measured motion (through simulate.c's setup and sim/calibrate.h's
 * simulation fit) or the EMG-based moments (through emg.c's computation and the moment
 * fit); the set, its standard errors and residuals are stored in one transaction. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/version.h"
#include "explore/explore_int.h"
#include "sim/calibrate.h"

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
    return f == SIM_CALIBRATE_K1 ? &law->k1 : f == SIM_CALIBRATE_K2 ? &law->k2 : &law->mu;
}

static int store_set(sqlite3 *db, const stage_sql *q, const explore_calibrate_opts *o, const compute_dyn_trial *ct,
                     size_t i0, size_t i1, const char *free_list, double factor, double rtol, double atol,
                     const sim_calibrate_param *params, const sim_calibrate_report *rep,
                     const double *resid, size_t nresid, explore_calibrate_result *res, pl_err *err)
{
    static const char *const fnames[3] = {"k1", "k2", "mu"};
    sqlite3_stmt *ss = stage_sql_get(q, EXPLORE_Q_INSERT_SET), *sv = stage_sql_get(q, EXPLORE_Q_INSERT_SET_VALUE);
    int rc = db_begin(db, err);
    if (!rc) {
        char now[32], desc[160];
        db_now(now, sizeof now);
        snprintf(desc, sizeof desc, "pitchlab calibrate on trial %lld (%s)", ct->trial_id,
                 o->target_emg ? "EMG-based moments" : "measured motion");
        stage_bind_text(ss, ":name", o->name);
        stage_bind_text(ss, ":description", desc);
        stage_bind_text(ss, ":target", o->target_emg ? "emg" : "motion");
        stage_bind_int(ss, ":trial_id", ct->trial_id);
        stage_bind_int(ss, ":frame_from", (long long)i0);
        stage_bind_int(ss, ":frame_to", (long long)i1);
        stage_bind_text(ss, ":free_coords", o->target_emg ? NULL : free_list);
        stage_bind_text(ss, ":start_set", ct->muscle_set);
        stage_bind_real(ss, ":bound_factor", factor);
        stage_bind_int(ss, ":nresid", (long long)rep->nresid);
        stage_bind_int(ss, ":dof", (long long)rep->dof);
        stage_bind_real(ss, ":rms", rep->rms);
        stage_bind_real(ss, ":sigma", rep->sigma);
        stage_bind_real(ss, ":initial_cost", rep->initial_cost);
        stage_bind_real(ss, ":cost", rep->cost);
        stage_bind_int(ss, ":iterations", (long long)rep->iterations);
        stage_bind_int(ss, ":max_iter", (long long)rep->opts.max_iter);
        stage_bind_real(ss, ":xtol", rep->opts.xtol);
        stage_bind_real(ss, ":gtol", rep->opts.gtol);
        stage_bind_real(ss, ":ftol", rep->opts.ftol);
        stage_bind_real(ss, ":rtol", o->target_emg ? NAN : rtol);
        stage_bind_real(ss, ":atol", o->target_emg ? NAN : atol);
        stage_bind_text(ss, ":param_hash", ct->param_hash);
        stage_bind_text(ss, ":pitchlab_version", pitchlab_version());
        stage_bind_text(ss, ":created_at", now);
        if (explore_bind_blob(ss, ":residuals", resid, nresid, 1))
            rc = pl_fail(err, PL_ENOMEM, "out of memory storing the muscle set");
        if (!rc)
            rc = stage_step(db, ss, "storing muscle_param_set", &res->set_id, err);
        for (long ph = -1; ph < (long)o->nswitch && !rc; ph++) {
            for (size_t k = 0; k < NM && !rc; k++) {
                int any = 0;
                for (size_t j = 0; j < rep->nparam; j++)
                    if (params[j].muscle == k && params[j].phase == (int)ph) {
                        char nm[16];
                        any = 1;
                        snprintf(nm, sizeof nm, ":%s", fnames[params[j].field]);
                        stage_bind_real(sv, nm, rep->value[j]);
                        snprintf(nm, sizeof nm, ":%s_se", fnames[params[j].field]);
                        stage_bind_real(sv, nm, rep->se[j]);
                        snprintf(nm, sizeof nm, ":%s_at_bound", fnames[params[j].field]);
                        stage_bind_int(sv, nm, rep->at_bound[j] != 0);
                    }
                if (!any) {
                    sqlite3_clear_bindings(sv);
                    continue;
                }
                stage_bind_int(sv, ":set_id", res->set_id);
                stage_bind_text(sv, ":muscle", explore_muscle_names[k]);
                stage_bind_int(sv, ":phase", ph + 1);
                stage_bind_text(sv, ":phase_switch", ph >= 0 ? o->switches[ph] : NULL);
                rc = stage_step(db, sv, "storing muscle_param_value", NULL, err);
            }
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc) {
            db_rollback(db);
            res->set_id = 0;
        }
    }
    return rc;
}

int explore_calibrate(sqlite3 *db, const explore_calibrate_opts *o, explore_calibrate_result **out, pl_err *err)
{
    static const char *const fnames[3] = {"k1", "k2", "mu"};
    if (out)
        *out = NULL;
    if (!db || !o || !out)
        return pl_fail(err, PL_EUSAGE, "explore_calibrate: NULL argument");
    if (!o->name || !o->name[0])
        return pl_fail(err, PL_EUSAGE, "calibrate needs --name SET for the fitted muscle set");
    if (explore_row_exists(db, "SELECT 1 FROM muscle_param_set WHERE name = ?1", o->name, 0))
        return pl_fail(err, PL_EUSAGE, "a muscle set named \"%s\" is stored already (choose another --name)", o->name);
    unsigned char mmask[NM];
    size_t nmus = 0;
    int fields[3];
    int rc = explore_parse_muscles(o->muscles ? o->muscles : "biceps,triceps", mmask, &nmus, err);
    if (!rc)
        rc = parse_fields(o->fields ? o->fields : "k1,mu", fields, err);
    const double factor = o->bound_factor > 0 ? o->bound_factor : 100.0;
    if (!rc && !(factor > 1 && isfinite(factor)))
        rc = pl_fail(err, PL_EUSAGE, "--bound-factor must be > 1, not %g", o->bound_factor);
    const size_t nparam = rc ? 0 : nmus * (size_t)(fields[0] + fields[1] + fields[2]);
    if (!rc && nparam > SIM_CALIBRATE_MAX_PARAMS)
        rc = pl_fail(err, PL_EUSAGE, "%zu constants to fit: at most %d", nparam, SIM_CALIBRATE_MAX_PARAMS);
    explore_sim_setup *s = rc ? NULL : calloc(1, sizeof *s);
    if (!rc && !s)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
    const char *free_list = o->free_coords ? o->free_coords : "elbow_flexion";
    double rtol = 0, atol = 0;
    explore_switch ps[EXPLORE_MAX_SWITCHES];
    if (!rc && (o->nswitch > EXPLORE_MAX_SWITCHES || (o->nswitch && !o->switches)))
        rc = pl_fail(err, PL_EUSAGE, "at most %d --switch options", EXPLORE_MAX_SWITCHES);
    stage_params *pp = NULL;
    stage_sql *q = NULL;
    if (!rc)
        rc = stage_params_open(db, &pp, err);
    unsigned which = EXPLORE_Q(EXPLORE_Q_INSERT_SET) | EXPLORE_Q(EXPLORE_Q_INSERT_SET_VALUE);
    if (o->target_emg)
        which |= EXPLORE_Q(EXPLORE_Q_ANALOG);
    if (!rc)
        rc = explore_sql_open(db, which, &q, err);
    if (!rc && !o->target_emg) {
        rc = explore_simulate_options(free_list, NULL, 0.0, o->switches, o->nswitch, s, ps, err);
        if (!rc)
            rc = explore_tolerances(pp, o->rtol, o->atol, &rtol, &atol, err);
    }
    for (size_t k = 0; !rc && o->target_emg && k < o->nswitch; k++)
        rc = explore_parse_switch(o->switches[k], &ps[k], err);
    size_t window = 0;
    double gain = 0;
    if (!rc && o->target_emg)
        rc = explore_emg_settings(pp, o->window, NAN, &window, &gain, err);
    compute_dyn_trial *ct = NULL;
    if (!rc)
        rc = explore_load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    size_t i0 = 0, i1 = 0;
    if (!rc)
        rc = explore_frame_range(ct, o->frame_from, o->frame_to, &i0, &i1, err);
    if (!rc)
        rc = explore_range_valid(ct, i0, i1, err);
    const size_t nf = i1 - i0;
    if (!rc && nf < 3)
        rc = pl_fail(err, PL_EUSAGE, "a calibration needs at least 3 frames, not %zu", nf);
    explore_calibrate_result *res = rc ? NULL : calloc(1, sizeof *res);
    if (!rc && !res)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the calibration");
    if (!rc)
        rc = explore_setup_sim(pp, ct, ps, o->nswitch, 0.0, rtol, atol, DYN_FORWARD_RK8PD, 0, s, err);
    sim_calibrate_param params[SIM_CALIBRATE_MAX_PARAMS];
    size_t np = 0;
    /* The base laws, then each switch's law of a fitted muscle (phase s). */
    for (long ph = -1; ph < (long)o->nswitch && !rc; ph++)
        for (size_t k = 0; k < NM && !rc; k++)
            for (int f = 0; f < 3 && !rc; f++) {
                if (!mmask[k] || !fields[f] || (ph >= 0 && s->sw[ph].muscle != k))
                    continue;
                if (np == SIM_CALIBRATE_MAX_PARAMS) {
                    rc = pl_fail(err, PL_EUSAGE, "more than %d constants to fit", SIM_CALIBRATE_MAX_PARAMS);
                    break;
                }
                dyn_muscle_law *law = ph < 0 ? &ct->model.muscle[k].law : &s->sw[ph].law;
                double init = *law_field(law, f);
                if (!(init > 0))
                    rc = pl_fail(err, PL_EDATA, "%s.%s starts at %g: its bounds are relative to it, so it must be > 0",
                                 explore_muscle_names[k], fnames[f], init);
                params[np] = (sim_calibrate_param){.muscle = k, .field = f, .phase = (int)ph, .lower = init / factor,
                                         .upper = init * factor, .initial = init};
                if (ph < 0)
                    snprintf(res->param[np], sizeof res->param[np], "%s.%s", explore_muscle_names[k], fnames[f]);
                else
                    snprintf(res->param[np], sizeof res->param[np], "%s.%s@%ld", explore_muscle_names[k], fnames[f],
                             ph + 1);
                res->initial[np] = init;
                np++;
            }
    sim_calibrate_opts co = {.max_iter = o->max_iter ? o->max_iter : 100, .xtol = 1e-8, .gtol = 1e-8, .ftol = 1e-10,
                   .fd_step = 1e-4};
    sim_calibrate_report rep;
    memset(&rep, 0, sizeof rep);
    double *resid = NULL, *t = NULL;
    size_t nresid = 0;
    explore_emg_work w;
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
            int crc = sim_calibrate_fit_motion(&ct->model, &s->cfg, t, nf, &ct->q[i0 * NQ], params, np, NULL, &co, &rep, NULL,
                                     NULL, resid);
            if (crc == SIM_CALIBRATE_ENOCONV)
                rc = pl_fail(err, PL_EDATA, "the calibration did not converge in %zu iterations (cost %g -> %g): "
                             "nothing stored", rep.iterations, rep.initial_cost, rep.cost);
            else if (crc == SIM_CALIBRATE_ESIM)
                rc = pl_fail(err, PL_EDATA, "the calibration's simulation failed: %s: nothing stored",
                             sim_simulate_strerror(rep.sim_simulate_status));
            else if (crc)
                rc = pl_fail(err, PL_EDATA, "calibration: %s", sim_calibrate_strerror(crc));
        }
    } else if (!rc) {
        rc = explore_emg_compute(q, pp, ct, o->map, o->mvc_trial_id, window, gain, i0, i1, &w, err);
        sim_calibrate_target targets[NM];
        size_t nt = 0;
        for (size_t j = 0; j < w.nmuscle && !rc; j++)
            if (mmask[w.muscle[j]])
                targets[nt++] = (sim_calibrate_target){.muscle = w.muscle[j], .coord = explore_muscle_coord[w.muscle[j]]};
        for (size_t k = 0; k < NM && !rc; k++) {
            int mapped = 0;
            for (size_t j = 0; j < nt; j++)
                mapped = mapped || targets[j].muscle == k;
            if (mmask[k] && !mapped)
                rc = pl_fail(err, PL_EUSAGE, "muscle %s has no EMG channel (--map %s=CHANNEL)", explore_muscle_names[k],
                             explore_muscle_names[k]);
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
            int crc = sim_calibrate_fit_moments(&ct->model, qq, qv, nf, targets, nt, vals, s->sw, o->nswitch, params, np, NULL,
                                      &co, &rep, NULL, NULL, resid);
            if (crc == SIM_CALIBRATE_ENOCONV)
                rc = pl_fail(err, PL_EDATA, "the calibration did not converge in %zu iterations (cost %g -> %g): "
                             "nothing stored", rep.iterations, rep.initial_cost, rep.cost);
            else if (crc)
                rc = pl_fail(err, PL_EDATA, "calibration: %s", sim_calibrate_strerror(crc));
        }
        free(vals);
        free(qq);
        free(qv);
    }
    explore_emg_work_free(&w);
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
        rc = store_set(db, q, o, ct, i0, i1, free_list, factor, rtol, atol, params, &rep, resid, nresid, res, err);
    }
    free(resid);
    free(t);
    free(s);
    compute_dyn_trial_free(ct);
    stage_sql_close(q);
    stage_params_close(pp);
    if (rc) {
        free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}
