/* emg.c - `pitchlab emg`: EMG-based muscle moments against the model's (explore.h, emg.h;
 * MODEL.md 8; schema/006_explorer.sql emg_result).
 *
 * Each mapped analog channel goes through sim/emg.h's chain (envelope, MVC normalisation,
 * the Marras moment with the trial's muscle lengths and velocities from the Lagrange run)
 * and is compared with the model's muscle moment on the muscle's main coordinate; the
 * results are stored in one transaction. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/blob.h"
#include "base/db.h"
#include "base/version.h"
#include "explore/explore_int.h"
#include "sim/emg.h"

/* Resets a statement of the table for its next use. */
static void done_with(sqlite3_stmt *st)
{
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
}

/* The frame envelope of channel `label` of trial `trial` (nframe values, malloc'd into *env),
 * read with statement st (EXPLORE_Q_ANALOG).
 * nframe_out (may be NULL) gets the trial's frames; the envelope covers them all. */
static int channel_envelope(sqlite3_stmt *st, long long trial, const char *label, size_t window, double **env,
                            size_t *nframe_out, pl_err *err)
{
    *env = NULL;
    sqlite3_bind_int64(st, 1, trial);
    sqlite3_bind_text(st, 2, label, -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st) != SQLITE_ROW) {
        done_with(st);
        return pl_fail(err, PL_ENOTFOUND, "trial %lld has no analog channel \"%s\"", trial, label);
    }
    double arate = sqlite3_column_double(st, 0), prate = sqlite3_column_double(st, 3);
    long long ns = sqlite3_column_int64(st, 1), nfr = sqlite3_column_int64(st, 4);
    size_t count = db_column_series_count(st, 2, 4);
    double spf_d = prate > 0 ? arate / prate : 0;
    size_t spf = spf_d >= 1 ? (size_t)floor(spf_d + 0.5) : 0;
    if (!spf || fabs(spf_d - (double)spf) > 1e-6 * spf_d || ns < 1 || nfr < 1 || count != (size_t)ns) {
        done_with(st);
        return pl_fail(err, PL_EDATA, "trial %lld, channel \"%s\": analog rate %g Hz is not a whole multiple of the "
                       "point rate %g Hz, or its samples are damaged", trial, label, arate, prate);
    }
    size_t n = (size_t)ns, nframe = (size_t)nfr;
    if (window > n) {
        done_with(st);
        return pl_fail(err, PL_EUSAGE, "--window %zu samples is longer than trial %lld (%zu analog samples)", window,
                       trial, n);
    }
    double *raw = malloc(n * sizeof *raw);
    double *e = malloc(nframe * sizeof *e);
    if (!raw || !e) {
        free(raw);
        free(e);
        done_with(st);
        return pl_fail(err, PL_ENOMEM, "out of memory for EMG channel \"%s\"", label);
    }
    int brc = db_column_series(st, 2, n, raw);
    done_with(st);
    if (brc) {
        free(raw);
        free(e);
        return pl_fail(err, PL_EDATA, "trial %lld, channel \"%s\": %s", trial, label, blob_strerror(brc));
    }
    /* The C3D values are already (raw - offset) x scale x gen_scale. */
    int erc = sim_emg_envelope(raw, n, 0.0, 1.0, 1.0, window, spf, nframe, e);
    free(raw);
    if (erc) {
        free(e);
        return pl_fail(err, erc == SIM_EMG_EWINDOW ? PL_EUSAGE : PL_EDATA, "trial %lld, EMG channel \"%s\": %s", trial,
                       label, sim_emg_strerror(erc));
    }
    *env = e;
    if (nframe_out)
        *nframe_out = nframe;
    return PL_OK;
}

/* muscle -> channel from the map text, else model_param emg_channel_<muscle>. */
static int emg_map(const stage_params *pp, const char *map, char chan[NM][EXPLORE_NAME_MAX], pl_err *err)
{
    memset(chan, 0, NM * EXPLORE_NAME_MAX);
    if (!map) {
        for (size_t k = 0; k < NM; k++) {
            char name[96];
            snprintf(name, sizeof name, "emg_channel_%s", explore_muscle_names[k]);
            const char *channel = stage_param_str(pp, name);
            snprintf(chan[k], EXPLORE_NAME_MAX, "%s", channel ? channel : "");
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
        if (!explore_muscle_index(p, (size_t)(eq - p), &k))
            return pl_fail(err, PL_EUSAGE, "--map: unknown muscle \"%.*s\" (biceps, triceps, deltoid, "
                           "pectoralis_major, infraspinatus)", (int)(eq - p), p);
        size_t cl = len - (size_t)(eq - p) - 1;
        if (chan[k][0] || cl >= EXPLORE_NAME_MAX)
            return pl_fail(err, PL_EUSAGE, "--map: muscle %s given twice or its channel name is too long",
                           explore_muscle_names[k]);
        memcpy(chan[k], eq + 1, cl);
        chan[k][cl] = '\0';
        if (!e)
            return PL_OK;
        p = e + 1;
    }
}

/* Frees the series and forgets them, so a second call (the caller's cleanup after a failed
 * explore_emg_compute) does nothing. */
void explore_emg_work_free(explore_emg_work *w)
{
    for (size_t k = 0; k < NM; k++) {
        free(w->emg_q[k]);
        free(w->model_q[k]);
        w->emg_q[k] = w->model_q[k] = NULL;
    }
}

int explore_emg_compute(const stage_sql *q, const stage_params *pp, const compute_dyn_trial *ct, const char *map,
                        long long mvc_trial, size_t window, double gain, size_t i0, size_t i1, explore_emg_work *w,
                        pl_err *err)
{
    memset(w, 0, sizeof *w);
    char chan[NM][EXPLORE_NAME_MAX];
    int rc = emg_map(pp, map, chan, err);
    double gamma = 0;
    if (!rc)
        rc = stage_param(pp, "emg_length_gamma", &gamma, err);
    const size_t nf = i1 - i0;
    dyn_lagrange_result *lr = rc ? NULL : malloc((i1 ? i1 : 1) * sizeof *lr);
    if (!rc && !lr)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the EMG moments");
    if (!rc)
        explore_run_inverse(&ct->model, ct->ball_release, ct->q, ct->qd, ct->qdd, ct->valid, 0, i1, lr);
    for (size_t k = 0; k < NM && !rc; k++) {
        if (!chan[k][0])
            continue;
        size_t j = w->nmuscle++;
        w->muscle[j] = k;
        memcpy(w->channel[j], chan[k], sizeof w->channel[j]);
        double *env = NULL, *mvc = NULL;
        size_t nframe = 0, nmvc = 0;
        rc = channel_envelope(stage_sql_get(q, EXPLORE_Q_ANALOG), ct->trial_id, chan[k], window, &env, &nframe, err);
        if (!rc && nframe != ct->nframes)
            rc = pl_fail(err, PL_EDATA, "trial %lld: %zu analog frames but %zu point frames", ct->trial_id, nframe,
                         ct->nframes);
        if (!rc && mvc_trial && mvc_trial != ct->trial_id)
            rc = channel_envelope(stage_sql_get(q, EXPLORE_Q_ANALOG), mvc_trial, chan[k], window, &mvc, &nmvc, err);
        if (!rc) {
            int erc = mvc ? sim_emg_max(mvc, nmvc, &w->mvc_max[j]) : sim_emg_max(env, nframe, &w->mvc_max[j]);
            if (!erc && !(w->mvc_max[j] > 0))
                erc = SIM_EMG_ERANGE;
            if (erc)
                rc = pl_fail(err, PL_EDATA, "MVC trial %lld, channel \"%s\": no signal to normalise by (%s)",
                             mvc ? mvc_trial : ct->trial_id, chan[k], sim_emg_strerror(erc));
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
            snprintf(name, sizeof name, "muscle_%s_pcsa_cm2", explore_muscle_names[k]);
            rc = stage_param(pp, name, &pcsa, err);
        }
        sim_emg_moment_param mp = {.gain = gain, .pcsa_cm2 = pcsa, .rest_length = law->e1, .gamma = gamma,
                               .vmax = law->vmax, .c_short = law->hill_short, .c_max = law->hill_len_max,
                               .c_len = law->hill_len};
        const size_t c = explore_muscle_coord[k];
        for (size_t i = 0; i < nf && !rc; i++) {
            const dyn_lagrange_result *r = &lr[i0 + i];
            w->model_q[j][i] = r->muscle_q[k][c];
            double a = env[i0 + i] / w->mvc_max[j], Q = NAN;
            if (isfinite(r->length[k]) && isfinite(a)) {
                int erc = sim_emg_moment(&mp, a, r->length[k], r->velocity[k], r->moment_arm[k][c], &Q, NULL);
                if (erc)
                    rc = pl_fail(err, PL_EDATA, "EMG moment of %s: %s", explore_muscle_names[k], sim_emg_strerror(erc));
            }
            w->emg_q[j][i] = Q;
        }
        free(env);
        free(mvc);
    }
    free(lr);
    if (rc)
        explore_emg_work_free(w);
    return rc;
}

void explore_emg_free(explore_emg_result *r)
{
    if (!r)
        return;
    for (size_t k = 0; k < r->nmuscle; k++) {
        free(r->m[k].sim_emg_moment);
        free(r->m[k].model_moment);
    }
    free(r);
}

static int store_emg(sqlite3 *db, const stage_sql *q, const explore_emg_opts *o, const compute_dyn_trial *ct,
                     const explore_emg_result *res, pl_err *err)
{
    sqlite3_stmt *st = stage_sql_get(q, EXPLORE_Q_INSERT_EMG);
    int rc = db_begin(db, err);
    if (rc)
        return rc;
    char now[32];
    db_now(now, sizeof now);
    for (size_t k = 0; k < res->nmuscle && !rc; k++) {
        const explore_emg_muscle *m = &res->m[k];
        stage_bind_int(st, ":trial_id", ct->trial_id);
        stage_bind_text(st, ":muscle", m->muscle);
        stage_bind_text(st, ":channel", m->channel);
        stage_bind_text(st, ":coord", m->coord);
        stage_bind_int(st, ":rms_window", (long long)res->window);
        stage_bind_int(st, ":mvc_trial_id", o->mvc_trial_id ? o->mvc_trial_id : ct->trial_id);
        stage_bind_real(st, ":mvc_max", m->mvc_max);
        stage_bind_real(st, ":gain", res->gain);
        stage_bind_text(st, ":muscle_set", ct->muscle_set);
        stage_bind_int(st, ":frame_from", (long long)res->frame_from);
        stage_bind_int(st, ":frame_to", (long long)res->frame_to);
        stage_bind_real(st, ":pearson_r", m->pearson_r);
        stage_bind_int(st, ":npair", (long long)m->npair);
        stage_bind_text(st, ":param_hash", ct->param_hash);
        stage_bind_text(st, ":pitchlab_version", pitchlab_version());
        stage_bind_text(st, ":created_at", now);
        if (explore_bind_blob(st, ":emg_moment", m->sim_emg_moment, res->frames, 1) ||
            explore_bind_blob(st, ":model_moment", m->model_moment, res->frames, 1))
            rc = pl_fail(err, PL_ENOMEM, "out of memory storing the EMG result");
        if (!rc)
            rc = stage_step(db, st, "storing emg_result", NULL, err);
    }
    if (!rc)
        rc = db_commit(db, err);
    if (rc)
        db_rollback(db);
    return rc;
}

/* Window and gain of the options or model_param. */
int explore_emg_settings(const stage_params *pp, size_t window_opt, double gain_opt, size_t *window, double *gain,
                         pl_err *err)
{
    int rc = PL_OK;
    *window = window_opt;
    *gain = gain_opt;
    if (!*window) {
        double w;
        rc = stage_param(pp, "emg_rms_window", &w, err);
        if (!rc && !(w >= 1 && w == floor(w) && w < 1e9))
            rc = pl_fail(err, PL_EDATA, "model parameter emg_rms_window must be a whole number >= 1, not %g", w);
        if (!rc)
            *window = (size_t)w;
    }
    if (!rc && isnan(*gain))
        rc = stage_param(pp, "emg_marras_gain_n_per_cm2", gain, err);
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
    stage_params *pp = NULL;
    stage_sql *q = NULL;
    int rc = stage_params_open(db, &pp, err);
    unsigned which = EXPLORE_Q(EXPLORE_Q_ANALOG);
    if (o->store)
        which |= EXPLORE_Q(EXPLORE_Q_INSERT_EMG);
    if (!rc)
        rc = explore_sql_open(db, which, &q, err);
    if (!rc)
        rc = explore_emg_settings(pp, o->window, o->gain, &window, &gain, err);
    if (!rc && o->mvc_trial_id && !explore_row_exists(db, "SELECT 1 FROM trial WHERE id = ?1", NULL, o->mvc_trial_id))
        rc = pl_fail(err, PL_ENOTFOUND, "no MVC trial %lld", o->mvc_trial_id);
    compute_dyn_trial *ct = NULL;
    if (!rc)
        rc = explore_load_trial(db, o->trial_id, o->muscle_set, &ct, err);
    size_t i0 = 0, i1 = 0;
    if (!rc)
        rc = explore_frame_range(ct, o->frame_from, o->frame_to, &i0, &i1, err);
    explore_emg_work w;
    memset(&w, 0, sizeof w);
    if (!rc)
        rc = explore_emg_compute(q, pp, ct, o->map, o->mvc_trial_id, window, gain, i0, i1, &w, err);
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
            snprintf(m->muscle, sizeof m->muscle, "%s", explore_muscle_names[k]);
            snprintf(m->channel, sizeof m->channel, "%s", w.channel[j]);
            snprintf(m->coord, sizeof m->coord, "%s", sim_whatif_coord_name(explore_muscle_coord[k]));
            m->mvc_max = w.mvc_max[j];
            m->sim_emg_moment = w.emg_q[j];
            m->model_moment = w.model_q[j];
            w.emg_q[j] = w.model_q[j] = NULL;
            if (sim_emg_pearson(m->sim_emg_moment, m->model_moment, res->frames, &m->pearson_r, &m->npair))
                m->pearson_r = NAN;
        }
    }
    explore_emg_work_free(&w);
    if (!rc && o->store)
        rc = store_emg(db, q, o, ct, res, err);
    compute_dyn_trial_free(ct);
    stage_sql_close(q);
    stage_params_close(pp);
    if (rc) {
        explore_emg_free(res);
        return rc;
    }
    *out = res;
    return PL_OK;
}
