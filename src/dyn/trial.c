/* trial.c - the dynamics of one trial and one model on plain arrays (trial.h; MODEL.md 3-5,
 * 4b, 7). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/trial.h"
#include "dyn/lagrange.h"
#include "dyn/newton.h"
#include "kin/cardan.h"
#include "kin/cycle.h"
#include "kin/deriv.h"

#define NQ DYN_TRIAL_NQ
#define NM DYN_TRIAL_NM
#define NCYC DYN_TRIAL_NCYC
#define NKIND DYN_TRIAL_NKIND
#define NCYCCOL DYN_TRIAL_NCYCCOL
#define NLOAD DYN_LOADS_NVAL
#define NPOW DYN_LOADS_NPOWER

const size_t dyn_trial_cycle_coord[DYN_TRIAL_NCYC] = {DYN_MODEL_ARM_GH_ABD, DYN_MODEL_ARM_GH_HABD, DYN_MODEL_ARM_GH_AXIAL,
                                                     DYN_MODEL_ARM_ELBOW_FLEX};

const char *dyn_trial_model_name(int model)
{
    return model == DYN_TRIAL_LAGRANGE ? "lagrange" : model == DYN_TRIAL_NEWTON ? "newton" : NULL;
}

void dyn_trial_result_free(dyn_trial_result *r)
{
    if (!r)
        return;
    free(r->net);
    free(r->drive);
    free(r->mq);
    free(r->len);
    free(r->vel);
    free(r->force);
    free(r->cyc);
    free(r->loads);
    free(r->power);
    free(r->cyc_load);
}

static int fail(dyn_trial_result *r, const char *fmt, const char *a)
{
    r->failed = 1;
    snprintf(r->reason, sizeof r->reason, fmt, a);
    return -1;
}

/* The value of series `col` (coordinate c of kind k) at frame i, NaN off a muscle's span. */
double dyn_trial_series(const dyn_trial_result *r, size_t n, size_t c, size_t k, size_t i)
{
    if (k == 0)
        return r->net[i * NQ + c];
    if (k == 1)
        return r->drive[i * NQ + c];
    if (!r->spans[k - 2][c])
        return NAN;
    return r->mq[((k - 2) * n + i) * NQ + c];
}

/* Fills r's arm (masses, L1..L8, GHJC, ball, muscle laws with the set's constants,
 * attachments) and builds it into *m with r->spans.  Returns 0, or -1 with r->failed and
 * r->reason when the trial's data cannot give an arm. */
int dyn_trial_arm(const dyn_trial_params *p, const dyn_trial_input *in, int model, dyn_trial_result *r, dyn_model *m)
{
    memset(r, 0, sizeof *r);
    r->ball_release = -1;
    r->arm_slot = NAN;
    if (!p || !in || model < 0 || model > 1)
        return fail(r, "%s", "dyn_trial_arm: no parameters or input, or an unknown model");
    if (!(in->mass > 0))
        return fail(r, "%s", "no body mass");
    dyn_model_arm_param *a = &r->arm;
    a->body_mass = in->mass;
    a->frac_trunk = p->frac[0];
    a->frac_upper = p->frac[1];
    a->frac_fore = p->frac[2];
    a->frac_hand = p->frac[3];
    a->trunk_length = in->L[0];
    a->trunk_radius = in->L[1];
    a->upper_radius = in->L[2];
    a->upper_length = in->L[3];
    a->fore_length = in->L[4];
    a->fore_radius = in->L[5];
    a->hand_length = in->L[6];
    a->hand_radius = in->L[7];
    snprintf(r->radii_source, sizeof r->radii_source, "markers");
    if (isfinite(in->elbow_width) && in->elbow_width > 0)
        a->upper_radius = 0.5 * in->elbow_width;
    if (isfinite(in->wrist_width) && in->wrist_width > 0)
        a->fore_radius = a->hand_radius = 0.5 * in->wrist_width;
    if (isfinite(in->elbow_width) || isfinite(in->wrist_width))
        snprintf(r->radii_source, sizeof r->radii_source, "L3 %s, L6 = L8 %s",
                 isfinite(in->elbow_width) ? "measured elbow width" : "markers",
                 isfinite(in->wrist_width) ? "measured wrist width" : "markers");
    memcpy(a->ghjc, in->ghjc, sizeof a->ghjc);
    a->gravity[2] = -p->gravity;
    a->with_muscles = 1;
    if (!p->ball_on[model]) {
        snprintf(r->ball_note, sizeof r->ball_note, "ball_mass_%s = 0", dyn_trial_model_name(model));
    } else if (!in->is_pitch) {
        snprintf(r->ball_note, sizeof r->ball_note, "not a pitching trial: no ball");
    } else if (!in->have_events) {
        snprintf(r->ball_note, sizeof r->ball_note, "no ball release found: the ball is left out");
    } else {
        r->ball = 1;
        r->ball_release = (long long)in->ev_frame[2];
        a->ball_mass = p->ball_mass;
    }
    const double scale = p->rest_ref > 0 ? in->L[3] / p->rest_ref : 1.0;
    for (size_t k = 0; k < NM; k++) {
        dyn_muscle_default_in li = p->law_in;
        li.pcsa_cm2 = p->pcsa[k];
        li.rest_length = p->rest[k] * scale;
        int mrc = dyn_muscle_defaults(&li, &a->muscle[k].law);
        if (mrc)
            return fail(r, "muscle law: %s", dyn_muscle_strerror(mrc));
        double *const field[3] = {&a->muscle[k].law.k1, &a->muscle[k].law.k2, &a->muscle[k].law.mu};
        for (int f = 0; f < 3; f++)
            if (p->set_has[k][f])
                *field[f] = p->set_val[k][f];
    }
    dyn_model_arm_landmarks lm = {
        .upper_length = a->upper_length,
        .biceps_insertion = -p->bi_z,
        .triceps_insertion = p->tri_z,
        .deltoid_lateral = -p->delt_y,
        .deltoid_fraction = -p->delt_z,
        .pec_anterior = p->pec_x,
        .pec_fraction = -p->pec_z,
        .infra_insertion = {p->infra_i[0], p->infra_i[1], 0.0},
    };
    memcpy(lm.rsac, in->rsac, sizeof lm.rsac);
    memcpy(lm.clav, in->clav, sizeof lm.clav);
    memcpy(lm.rsaa, in->rsaa, sizeof lm.rsaa);
    memcpy(lm.infra_origin_offset, p->infra_o, sizeof lm.infra_origin_offset);
    int mrc = dyn_model_arm_attachments(&lm, a);
    if (!mrc)
        mrc = dyn_model_arm_build(a, m);
    if (mrc)
        return fail(r, "arm model: %s", dyn_model_strerror(mrc));
    for (size_t k = 0; k < NM; k++)
        if (dyn_model_muscle_spans(m, k, r->spans[k]))
            return fail(r, "%s", "arm model: muscle spans");
    return 0;
}

/* The loads' peaks over FC..MIR and the shoulder's and elbow's energies from foot plant
 * (FP100 when found, else FC) to BR (src/dyn/loads.h).  Returns 0, or -1 with r->failed. */
static int load_reductions(const dyn_trial_input *in, double rate, dyn_trial_result *r)
{
    const size_t n = in->n, fc = in->ev_frame[0], br = in->ev_frame[2], mir = in->ev_frame[3];
    for (size_t c = 0; c < NLOAD; c++) {
        double mx, mn;
        size_t ax, an;
        if (dyn_loads_peak(r->loads + c, n, NLOAD, fc, mir, &mx, &ax, &mn, &an))
            return fail(r, "%s", "loads: peak window outside the trial");
        r->peak[c][0] = mx;
        r->peak[c][1] = ax == (size_t)-1 ? -1.0 : (double)ax;
        r->peak[c][2] = mn;
        r->peak[c][3] = an == (size_t)-1 ? -1.0 : (double)an;
    }
    r->start_event = "FC";
    r->start_frame = (long long)fc;
    if (in->fp100 >= 0 && (size_t)in->fp100 <= br) {
        r->start_event = "FP100";
        r->start_frame = in->fp100;
    }
    double e[DYN_LOADS_NJOINT][3];
    if (!(rate > 0) || dyn_loads_arm_energy(r->power, n, (size_t)r->start_frame, br, 1.0 / rate, e, &r->energy_skipped))
        return fail(r, "%s", "loads: the energies need a point rate and FC/FP100 before BR");
    memcpy(r->energy, e, sizeof r->energy);
    return 0;
}

/* The arm's lab is the heading frame: trunk translations and their rates as H' p (H is
 * constant), angles unchanged. */
void dyn_trial_to_heading(const double H[9], double *q, double *qd, double *qdd)
{
    double *v3[3] = {q, qd, qdd};
    for (int s = 0; s < 3; s++) {
        double x[3] = {v3[s][0], v3[s][1], v3[s][2]};
        for (int c = 0; c < 3; c++)
            v3[s][c] = H[c] * x[0] + H[3 + c] * x[1] + H[6 + c] * x[2];
    }
}

/* Allocates r's per-frame arrays for n frames.  Returns 0, or -1 with r->failed. */
static int alloc_frames(dyn_trial_result *r, size_t n)
{
    r->net = malloc(n * NQ * sizeof(double));
    r->drive = malloc(n * NQ * sizeof(double));
    r->mq = malloc(NM * n * NQ * sizeof(double));
    r->len = malloc(n * NM * sizeof(double));
    r->vel = malloc(n * NM * sizeof(double));
    r->force = malloc(n * NM * sizeof(double));
    r->loads = malloc(n * NLOAD * sizeof(double));
    r->power = malloc(n * NPOW * sizeof(double));
    r->arm_slot = NAN;
    if (!r->net || !r->drive || !r->mq || !r->len || !r->vel || !r->force || !r->loads || !r->power)
        return fail(r, "%s", "out of memory for the moments");
    return 0;
}

/* Frames without results, and why (the last engine message). */
typedef struct frame_tally {
    size_t no_kin, no_engine;
    const char *engine_msg;
} frame_tally;

/* Frame i's inputs: the GHJC path into the upper arm of each of the nm arms m (with the
 * ghjc_path option), q, qd, qdd in the heading frame.  Returns 1 when the frame has every
 * value (valid, all finite). */
static int frame_state(const dyn_trial_input *in, size_t i, dyn_model *m, size_t nm, double *q, double *qd,
                       double *qdd)
{
    int ok = in->valid[i] != 0;
    if (in->gpath) {
        const double *g = &in->gpath[3 * i], *gv = &in->gvel[3 * i], *ga = &in->gacc[3 * i];
        for (size_t k = 0; k < nm; k++) {
            dyn_model_body *up = &m[k].body[DYN_MODEL_ARM_UPPER];
            memcpy(up->offset, g, sizeof up->offset);
            memcpy(up->offset_rate, gv, sizeof up->offset_rate);
            memcpy(up->offset_accel, ga, sizeof up->offset_accel);
        }
        for (size_t k = 0; k < 3; k++)
            ok = ok && isfinite(g[k]) && isfinite(gv[k]) && isfinite(ga[k]);
    }
    memcpy(q, &in->q[i * NQ], NQ * sizeof *q);
    memcpy(qd, &in->qd[i * NQ], NQ * sizeof *qd);
    memcpy(qdd, &in->qdd[i * NQ], NQ * sizeof *qdd);
    dyn_trial_to_heading(in->H, q, qd, qdd);
    for (size_t c = 0; ok && c < NQ; c++)
        ok = isfinite(q[c]) && isfinite(qd[c]) && isfinite(qdd[c]);
    return ok;
}

/* Stores frame i of `model` into r: the Lagrangian result lr (status lrc) and the
 * Newton-Euler one nr (status nrc, made only after lrc = 0; neither used when the frame is
 * not ok), the loads on arm m, the check between the two engines. */
static void frame_store(dyn_trial_result *r, int model, const dyn_trial_input *in, size_t i, int ok, int lrc,
                        const dyn_lagrange_result *lr, int nrc, const dyn_newton_result *nr, const dyn_model *m,
                        frame_tally *ft)
{
    const size_t n = in->n;
    int erc = 0;
    if (ok) {
        if ((erc = lrc))
            ft->engine_msg = dyn_lagrange_strerror(erc);
        else if ((erc = nrc))
            ft->engine_msg = dyn_newton_strerror(erc);
        else if ((erc = dyn_loads_arm(m, nr, &r->loads[i * NLOAD], &r->power[i * NPOW])))
            ft->engine_msg = dyn_loads_strerror(erc);
        else if (in->have_events && i == in->ev_frame[2] && dyn_loads_arm_slot(nr, &r->arm_slot))
            r->arm_slot = NAN;
    }
    if (!ok || erc) {
        if (!ok)
            ft->no_kin++;
        else
            ft->no_engine++;
        for (size_t c = 0; c < NQ; c++)
            r->net[i * NQ + c] = r->drive[i * NQ + c] = NAN;
        for (size_t k = 0; k < NM; k++) {
            for (size_t c = 0; c < NQ; c++)
                r->mq[(k * n + i) * NQ + c] = NAN;
            r->len[i * NM + k] = r->vel[i * NM + k] = r->force[i * NM + k] = NAN;
        }
        for (size_t k = 0; k < NLOAD; k++)
            r->loads[i * NLOAD + k] = NAN;
        for (size_t k = 0; k < NPOW; k++)
            r->power[i * NPOW + k] = NAN;
        return;
    }
    const double *own = model == 0 ? lr->net : nr->q, *other = model == 0 ? nr->q : lr->net;
    double big = 0;
    for (size_t c = 0; c < NQ; c++)
        big = fmax(big, fabs(own[c]));
    for (size_t c = 0; c < NQ && big > 0; c++) {
        double rel = fabs(own[c] - other[c]) / fmax(fabs(own[c]), 1e-6 * big);
        if (!(rel <= r->check))
            r->check = rel;
    }
    for (size_t c = 0; c < NQ; c++) {
        double sm = 0;
        for (size_t k = 0; k < NM; k++) {
            r->mq[(k * n + i) * NQ + c] = lr->muscle_q[k][c];
            sm += lr->muscle_q[k][c];
        }
        r->net[i * NQ + c] = own[c];
        r->drive[i * NQ + c] = own[c] - sm;
    }
    for (size_t k = 0; k < NM; k++) {
        r->len[i * NM + k] = lr->length[k];
        r->vel[i * NM + k] = lr->velocity[k];
        r->force[i * NM + k] = lr->force[k];
    }
}

static int finish(const dyn_trial_params *p, const dyn_trial_input *in, dyn_trial_result *r, const frame_tally *ft);

/* Builds the arm and runs every frame into *r.  Returns 0, or -1 with r->failed and
 * r->reason set when the pair cannot be computed (its data, or memory). */
int dyn_trial_compute(const dyn_trial_params *p, const dyn_trial_input *in, int model, dyn_trial_result *r)
{
    dyn_model m;
    if (dyn_trial_arm(p, in, model, r, &m) || alloc_frames(r, in->n))
        return -1;
    frame_tally ft = {0, 0, ""};
    for (size_t i = 0; i < in->n; i++) {
        if (r->ball && (long long)i == r->ball_release)
            m.body[DYN_MODEL_ARM_BALL].mass = 0; /* from ball release on the hand is empty */
        double q[NQ], qd[NQ], qdd[NQ];
        dyn_lagrange_result lr;
        dyn_newton_result nr;
        int ok = frame_state(in, i, &m, 1, q, qd, qdd);
        int lrc = ok ? dyn_lagrange_inverse(&m, q, qd, qdd, &lr) : 0;
        int nrc = ok && !lrc ? dyn_newton_inverse(&m, q, qd, qdd, &nr) : 0;
        frame_store(r, model, in, i, ok, lrc, &lr, nrc, &nr, &m, &ft);
    }
    return finish(p, in, r, &ft);
}

int dyn_trial_compute_pair(const dyn_trial_params *p, const dyn_trial_input *in, dyn_trial_result r[2])
{
    dyn_model m[2];
    int bad = 0;
    for (int k = 0; k < 2; k++)
        bad |= dyn_trial_arm(p, in, k, &r[k], &m[k]) != 0;
    /* The two arms differ only in the ball, their last body (dyn_trial_arm); anything else,
     * or an arm that could not be built, and each model is computed on its own. */
    if (bad || m[0].nbody != DYN_MODEL_ARM_BALL + 1 || m[1].nbody != m[0].nbody) {
        int rc0 = dyn_trial_compute(p, in, 0, &r[0]), rc1 = dyn_trial_compute(p, in, 1, &r[1]);
        return rc0 || rc1 ? -1 : 0;
    }
    if (alloc_frames(&r[0], in->n) | alloc_frames(&r[1], in->n)) {
        fail(&r[0], "%s", "out of memory for the moments");
        fail(&r[1], "%s", "out of memory for the moments");
        return -1;
    }
    frame_tally ft[2] = {{0, 0, ""}, {0, 0, ""}};
    for (size_t i = 0; i < in->n; i++) {
        for (int k = 0; k < 2; k++)
            if (r[k].ball && (long long)i == r[k].ball_release)
                m[k].body[DYN_MODEL_ARM_BALL].mass = 0;
        double q[NQ], qd[NQ], qdd[NQ];
        dyn_lagrange_result lr[2];
        dyn_newton_result nr[2];
        int ok = frame_state(in, i, m, 2, q, qd, qdd);
        /* Both engines on model 0's arm with each model's ball (test_pair_equals_single: the
         * same bits as each model's own arm). */
        const double ball1 = m[1].body[DYN_MODEL_ARM_BALL].mass;
        int lrc = ok ? dyn_lagrange_inverse_pair(&m[0], ball1, q, qd, qdd, lr) : 0;
        int nrc = ok && !lrc ? dyn_newton_inverse_pair(&m[0], ball1, q, qd, qdd, nr) : 0;
        for (int k = 0; k < 2; k++)
            frame_store(&r[k], k, in, i, ok, lrc, &lr[k], nrc, &nr[k], &m[k], &ft[k]);
    }
    int rc0 = finish(p, in, &r[0], &ft[0]), rc1 = finish(p, in, &r[1], &ft[1]);
    return rc0 || rc1 ? -1 : 0;
}

/* After the frames: why frames have no results, the pitch cycle, the loads' reductions. */
static int finish(const dyn_trial_params *p, const dyn_trial_input *in, dyn_trial_result *r, const frame_tally *ft)
{
    const size_t n = in->n, no_kin = ft->no_kin, no_engine = ft->no_engine;
    const char *engine_msg = ft->engine_msg;
    r->frames_null = no_kin + no_engine;
    if (no_kin && no_engine)
        snprintf(r->null_reason, sizeof r->null_reason, "%zu frames without kinematics (long marker gaps or invalid "
                 "segment frames); %zu frames the engines refused (%s)", no_kin, no_engine, engine_msg);
    else if (no_kin)
        snprintf(r->null_reason, sizeof r->null_reason, "%zu frames without kinematics (long marker gaps or invalid "
                 "segment frames)", no_kin);
    else if (no_engine)
        snprintf(r->null_reason, sizeof r->null_reason, "%zu frames the engines refused (%s)", no_engine, engine_msg);
    if (!in->have_events)
        return 0;
    size_t np = p->cycle_points;
    r->cyc = malloc(np * NCYCCOL * sizeof(double));
    r->cyc_load = malloc(np * NLOAD * sizeof(double));
    double *x = malloc(n * sizeof *x), *out = malloc(np * sizeof *out);
    kin_cycle_ws *cws = kin_cycle_ws_alloc(); /* one spline factorisation for every curve */
    if (!r->cyc || !r->cyc_load || !x || !out || !cws) {
        free(x);
        free(out);
        kin_cycle_ws_free(cws);
        fail(r, "%s", "out of memory for the pitch cycle");
        return -1;
    }
    kin_cycle_events ce = {in->ev_frame[0], in->ev_frame[1], in->ev_frame[2], in->ev_frame[3]};
    for (size_t c = 0; c < NCYC && !r->failed; c++)
        for (size_t k = 0; k < NKIND; k++) {
            size_t col = c * NKIND + k;
            for (size_t i = 0; i < n; i++)
                x[i] = dyn_trial_series(r, n, dyn_trial_cycle_coord[c], k, i);
            for (int e = 0; e < 4; e++)
                r->ev[e][col] = x[in->ev_frame[e]];
            int crc = 0;
            if (k >= 2 && !r->spans[k - 2][dyn_trial_cycle_coord[c]]) {
                for (size_t j = 0; j < np; j++)
                    out[j] = NAN;
            } else {
                crc = in->landmark ? kin_cycle_register_ws(cws, x, n, &ce, in->ev_pct[1], in->ev_pct[2], out, np)
                                  : kin_cycle_normalise_ws(cws, x, n, &ce, out, np);
            }
            if (crc) {
                fail(r, "pitch cycle: %s", kin_cycle_strerror(crc));
                break;
            }
            for (size_t j = 0; j < np; j++)
                r->cyc[j * NCYCCOL + col] = out[j];
        }
    for (size_t c = 0; c < NLOAD && !r->failed; c++) {
        for (size_t i = 0; i < n; i++)
            x[i] = r->loads[i * NLOAD + c];
        for (int e = 0; e < 4; e++)
            r->ev_load[e][c] = x[in->ev_frame[e]];
        int crc = in->landmark ? kin_cycle_register_ws(cws, x, n, &ce, in->ev_pct[1], in->ev_pct[2], out, np)
                              : kin_cycle_normalise_ws(cws, x, n, &ce, out, np);
        if (crc) {
            fail(r, "pitch cycle of the loads: %s", kin_cycle_strerror(crc));
            break;
        }
        for (size_t j = 0; j < np; j++)
            r->cyc_load[j * NLOAD + c] = out[j];
    }
    free(x);
    free(out);
    kin_cycle_ws_free(cws);
    if (r->failed)
        return -1;
    return load_reductions(in, in->rate, r);
}


void dyn_trial_heading_frames(const double H[9], size_t n, double *q, double *qd, double *qdd, unsigned char *valid)
{
    for (size_t i = 0; i < n; i++) {
        double *qi = &q[i * NQ], *qdi = &qd[i * NQ], *qddi = &qdd[i * NQ];
        dyn_trial_to_heading(H, qi, qdi, qddi);
        int ok = valid[i] != 0;
        for (size_t c = 0; ok && c < NQ; c++)
            ok = isfinite(qi[c]) && isfinite(qdi[c]) && isfinite(qddi[c]);
        valid[i] = (unsigned char)ok;
    }
}

int dyn_trial_ghjc_path(const double *ghjc, const double *q, size_t n, const double dir[3], double rate, int spline,
                        double spline_cutoff_hz, double **path, double **vel, double **acc, double mean[3], char *why,
                        size_t nwhy)
{
    *path = *vel = *acc = NULL;
    if (!(rate > 0)) {
        snprintf(why, nwhy, "ghjc_path = 1 needs the point rate to differentiate the GHJC path");
        return -1;
    }
    double *gp = malloc((n ? n : 1) * 3 * sizeof *gp), *gv = malloc((n ? n : 1) * 3 * sizeof *gv);
    double *ga = malloc((n ? n : 1) * 3 * sizeof *ga);
    double *x = malloc((n ? n : 1) * sizeof *x), *d1 = malloc((n ? n : 1) * sizeof *d1);
    double *d2 = malloc((n ? n : 1) * sizeof *d2);
    kin_deriv_ws *ws = NULL;
    int drc = !gp || !gv || !ga || !x || !d1 || !d2 ? KIN_DERIV_ENOMEM : 0;
    for (size_t i = 0; !drc && i < n; i++) {
        const double *qi = &q[i * NQ];
        const double *gl = &ghjc[3 * i];
        double R[9];
        int fin = isfinite(gl[0]) && isfinite(gl[1]) && isfinite(gl[2]);
        for (size_t k = 0; k < 6; k++)
            fin = fin && isfinite(qi[k]);
        if (!fin || kin_cardan_trunk_matrix(&qi[3], dir, R)) {
            for (size_t k = 0; k < 3; k++)
                gp[3 * i + k] = NAN;
            continue;
        }
        for (size_t c = 0; c < 3; c++)
            gp[3 * i + c] = R[c] * (gl[0] - qi[0]) + R[3 + c] * (gl[1] - qi[1]) + R[6 + c] * (gl[2] - qi[2]);
    }
    double h = 1.0 / rate, lambda = 0;
    if (!drc && spline && !(drc = kin_deriv_spline_lambda(spline_cutoff_hz, rate, &lambda)))
        drc = kin_deriv_ws_alloc(&ws, n);
    double sum[3] = {0, 0, 0};
    size_t used = 0;
    for (size_t c = 0; c < 3 && !drc; c++) {
        for (size_t i = 0; i < n; i++)
            x[i] = gp[3 * i + c];
        drc = spline ? kin_deriv_smoothing_spline(ws, x, n, h, lambda, NULL, d1, d2)
                     : kin_deriv_central(x, n, h, KIN_DERIV_END_ONE_SIDED, d1, d2);
        for (size_t i = 0; !drc && i < n; i++) {
            gv[3 * i + c] = d1[i];
            ga[3 * i + c] = d2[i];
        }
    }
    for (size_t i = 0; !drc && i < n; i++) {
        const double *g = &gp[3 * i], *v = &gv[3 * i], *a = &ga[3 * i];
        if (!(isfinite(g[0] + g[1] + g[2]) && isfinite(v[0] + v[1] + v[2]) && isfinite(a[0] + a[1] + a[2])))
            continue;
        for (size_t c = 0; c < 3; c++)
            sum[c] += g[c];
        used++;
    }
    kin_deriv_ws_free(ws);
    free(x);
    free(d1);
    free(d2);
    if (drc)
        snprintf(why, nwhy, "%s%s", drc == KIN_DERIV_ENOMEM ? "out of memory for the GHJC path" : "derivatives of the GHJC path: ",
                 drc == KIN_DERIV_ENOMEM ? "" : kin_deriv_strerror(drc));
    else if (!used)
        snprintf(why, nwhy, "ghjc_path = 1, but no frame has a GHJC path with its rates");
    if (drc || !used) {
        free(gp);
        free(gv);
        free(ga);
        return -1;
    }
    for (size_t c = 0; c < 3; c++)
        mean[c] = sum[c] / (double)used;
    *path = gp;
    *vel = gv;
    *acc = ga;
    return 0;
}
