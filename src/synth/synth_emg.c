/* synth_emg.c - synthetic EMG from the model's muscle forces (synth_emg.h).
 *
 * The arm is MODEL.md 4's four cylinders with MODEL.md 5's five elements, built the way
 * the dynamics stage builds a trial's arm (src/compute/compute_dyn.c): segment masses from the
 * truth, rest lengths scaled by L4 / rest_reference, attachments by dyn_model_arm_attachments,
 * laws by dyn_muscle_defaults.  The ball is left out: it changes net moments, never an
 * element's tension, which depends on l and ldot alone.
 *
 * Everything streams frame by frame (the activation of frame f + 1 is computed before the
 * analog samples of frame f are written), so nothing is allocated and the synthesizer's
 * threads may call this freely. */
#include "synth/synth_emg.h"

#include <math.h>
#include <string.h>

#include "dyn/lagrange.h"
#include "dyn/model.h"
#include "dyn/muscle.h"

#define NQ DYN_MODEL_ARM_NCOORD
/* Frames whose tensions synth_emg_write keeps between its two passes (32 bytes each). */
#define SYNTH_EMG_KEEP_FRAMES 1024u

static const char *const messages[SYNTH_EMG_NSTATUS] = {
    [SYNTH_EMG_OK] = "success",
    [SYNTH_EMG_E_ARG] = "synth_emg: NULL pointer, no frames, or an analog layout that cannot hold four channels",
    [SYNTH_EMG_E_RANGE] = "synth_emg: a parameter or truth value outside its range or not finite",
    [SYNTH_EMG_E_MODEL] = "synth_emg: the arm model refused the segments or muscle constants",
    [SYNTH_EMG_E_DYNAMICS] = "synth_emg: inverse dynamics failed at a frame",
};

const char *synth_emg_strerror(int code)
{
    if (code < 0 || code >= SYNTH_EMG_NSTATUS)
        return "synth_emg: unknown status";
    return messages[code];
}

void synth_emg_params_default(synth_emg_params *p)
{
    static const double pcsa[SYNTH_EMG_NMUSCLE] = {8.2, 40.0, 25.0, 15.9, 11.9};
    static const double rest[SYNTH_EMG_NMUSCLE] = {0.270, 0.270, 0.181, 0.202, 0.140};
    memset(p, 0, sizeof *p);
    memcpy(p->pcsa_cm2, pcsa, sizeof pcsa);
    memcpy(p->rest_m, rest, sizeof rest);
    p->rest_reference_m = 0.30;
    p->sigma_n_cm2 = 35.0;
    p->passive_strain = 0.5;
    p->active_strain = 0.1;
    p->vmax_rest_per_s = 10.0;
    p->hill_short = 0.25;
    p->hill_len_max = 1.8;
    p->hill_len = 0.17;
    p->biceps_insertion = 0.02;
    p->triceps_insertion = 0.02;
    p->deltoid_lateral = 0.01;
    p->deltoid_fraction = 0.45;
    p->pec_anterior = 0.01;
    p->pec_fraction = 0.15;
    p->infra_origin_offset[0] = -0.01;
    p->infra_origin_offset[1] = 0.08;
    p->infra_origin_offset[2] = -0.05;
    p->infra_insertion[0] = -0.018;
    p->infra_insertion[1] = -0.018;
    p->gravity = 9.81;
    p->tonic = 0.05;
    p->volts = 1.5e-3;
}

static int finite_all(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static int check_params(const synth_emg_params *p)
{
    const double v[] = {p->rest_reference_m, p->sigma_n_cm2, p->passive_strain, p->active_strain,
                        p->vmax_rest_per_s, p->hill_short, p->hill_len_max, p->hill_len,
                        p->biceps_insertion, p->triceps_insertion, p->deltoid_lateral,
                        p->deltoid_fraction, p->pec_anterior, p->pec_fraction, p->gravity,
                        p->tonic, p->volts};
    if (!finite_all(v, sizeof v / sizeof v[0]) || !finite_all(p->pcsa_cm2, SYNTH_EMG_NMUSCLE) ||
        !finite_all(p->rest_m, SYNTH_EMG_NMUSCLE) || !finite_all(p->infra_origin_offset, 3) ||
        !finite_all(p->infra_insertion, 3))
        return SYNTH_EMG_E_RANGE;
    for (size_t k = 0; k < SYNTH_EMG_NMUSCLE; k++)
        if (!(p->pcsa_cm2[k] > 0) || !(p->rest_m[k] > 0))
            return SYNTH_EMG_E_RANGE;
    if (p->rest_reference_m < 0 || !(p->sigma_n_cm2 > 0) || p->gravity < 0 || p->tonic < 0 ||
        !(p->tonic < 1) || !(p->volts > 0))
        return SYNTH_EMG_E_RANGE;
    return SYNTH_EMG_OK;
}

static int check_truth(const synth_emg_truth *tr)
{
    if (!tr->q || !tr->qdot || tr->n_frames == 0)
        return SYNTH_EMG_E_ARG;
    if (!(tr->rate_hz > 0) || !isfinite(tr->rate_hz))
        return SYNTH_EMG_E_RANGE;
    for (size_t i = 0; i < 8; i++)
        if (!(tr->L[i] > 0) || !isfinite(tr->L[i]))
            return SYNTH_EMG_E_RANGE;
    for (size_t i = 0; i < 4; i++)
        if (!(tr->mass_kg[i] > 0) || !isfinite(tr->mass_kg[i]))
            return SYNTH_EMG_E_RANGE;
    if (!finite_all(tr->ghjc, 3) || !finite_all(tr->rsac, 3) || !finite_all(tr->clav, 3) ||
        !finite_all(tr->rsaa, 3))
        return SYNTH_EMG_E_RANGE;
    return SYNTH_EMG_OK;
}

/* The arm of the trial and F_max of every element. */
static int build_arm(const synth_emg_params *p, const synth_emg_truth *tr, dyn_model *m,
                     double fmax[SYNTH_EMG_NMUSCLE])
{
    dyn_model_arm_param a;
    memset(&a, 0, sizeof a);
    double total = tr->mass_kg[0] + tr->mass_kg[1] + tr->mass_kg[2] + tr->mass_kg[3];
    /* Only the segment masses are known: their sum stands in for the body mass, so the
     * fractions give the masses back exactly. */
    a.body_mass = total;
    a.frac_trunk = tr->mass_kg[0] / total;
    a.frac_upper = tr->mass_kg[1] / total;
    a.frac_fore = tr->mass_kg[2] / total;
    a.frac_hand = tr->mass_kg[3] / total;
    a.trunk_length = tr->L[0];
    a.trunk_radius = tr->L[1];
    a.upper_radius = tr->L[2];
    a.upper_length = tr->L[3];
    a.fore_length = tr->L[4];
    a.fore_radius = tr->L[5];
    a.hand_length = tr->L[6];
    a.hand_radius = tr->L[7];
    memcpy(a.ghjc, tr->ghjc, sizeof a.ghjc);
    a.gravity[2] = -p->gravity;
    a.with_muscles = 1;
    const double scale = p->rest_reference_m > 0 ? tr->L[3] / p->rest_reference_m : 1.0;
    for (size_t k = 0; k < SYNTH_EMG_NMUSCLE; k++) {
        dyn_muscle_default_in in = {
            .pcsa_cm2 = p->pcsa_cm2[k],
            .rest_length = p->rest_m[k] * scale,
            .sigma_n_cm2 = p->sigma_n_cm2,
            .passive_strain = p->passive_strain,
            .active_strain = p->active_strain,
            .vmax_rest_per_s = p->vmax_rest_per_s,
            .hill_short = p->hill_short,
            .hill_len_max = p->hill_len_max,
            .hill_len = p->hill_len,
        };
        if (dyn_muscle_defaults(&in, &a.muscle[k].law) != DYN_MUSCLE_OK)
            return SYNTH_EMG_E_RANGE;
        fmax[k] = p->sigma_n_cm2 * p->pcsa_cm2[k];
    }
    dyn_model_arm_landmarks lm = {
        .upper_length = tr->L[3],
        .biceps_insertion = p->biceps_insertion,
        .triceps_insertion = p->triceps_insertion,
        .deltoid_lateral = p->deltoid_lateral,
        .deltoid_fraction = p->deltoid_fraction,
        .pec_anterior = p->pec_anterior,
        .pec_fraction = p->pec_fraction,
    };
    memcpy(lm.rsac, tr->rsac, sizeof lm.rsac);
    memcpy(lm.clav, tr->clav, sizeof lm.clav);
    memcpy(lm.rsaa, tr->rsaa, sizeof lm.rsaa);
    memcpy(lm.infra_origin_offset, p->infra_origin_offset, sizeof lm.infra_origin_offset);
    memcpy(lm.infra_insertion, p->infra_insertion, sizeof lm.infra_insertion);
    if (dyn_model_arm_attachments(&lm, &a) != DYN_MODEL_OK || dyn_model_arm_build(&a, m) != DYN_MODEL_OK)
        return SYNTH_EMG_E_MODEL;
    return SYNTH_EMG_OK;
}

typedef struct frame_ctx {
    const synth_emg_params *p;
    const synth_emg_truth *tr;
    dyn_model m;
    double fmax[SYNTH_EMG_NMUSCLE];
    double lo[SYNTH_EMG_NCHANNEL], span[SYNTH_EMG_NCHANNEL]; /* the trial's tension range, N */
} frame_ctx;

static int ctx_init(frame_ctx *c, const synth_emg_params *p, const synth_emg_truth *tr)
{
    if (!p || !tr)
        return SYNTH_EMG_E_ARG;
    int rc = check_truth(tr);
    if (!rc)
        rc = check_params(p);
    if (!rc)
        rc = build_arm(p, tr, &c->m, c->fmax);
    c->p = p;
    c->tr = tr;
    return rc;
}

/* Tension of the four recorded elements at frame f. */
static int frame_force(const frame_ctx *c, size_t f, double F[SYNTH_EMG_NCHANNEL])
{
    const synth_emg_truth *tr = c->tr;
    const double *q = tr->q + f * NQ, *qd = tr->qdot + f * NQ;
    double acc[NQ];
    const double *qdd = acc;
    if (tr->qddot) {
        qdd = tr->qddot + f * NQ;
    } else {
        size_t lo = f > 0 ? f - 1 : f, hi = f + 1 < tr->n_frames ? f + 1 : f;
        for (size_t i = 0; i < NQ; i++)
            acc[i] = hi > lo ? (tr->qdot[hi * NQ + i] - tr->qdot[lo * NQ + i]) * tr->rate_hz / (double)(hi - lo)
                             : 0.0;
    }
    if (!finite_all(q, NQ) || !finite_all(qd, NQ) || !finite_all(qdd, NQ))
        return SYNTH_EMG_E_RANGE;
    /* The tensions alone (the same numbers as dyn_lagrange_inverse's, without the energies
     * the net moments need). */
    double len[DYN_MODEL_MAX_MUSCLES], vel[DYN_MODEL_MAX_MUSCLES], force[DYN_MODEL_MAX_MUSCLES];
    if (dyn_lagrange_muscles(&c->m, q, qd, len, vel, force) != DYN_LAGRANGE_OK)
        return SYNTH_EMG_E_DYNAMICS;
    memcpy(F, force, SYNTH_EMG_NCHANNEL * sizeof *F);
    return SYNTH_EMG_OK;
}

/* The range of each tension over the trial, from the frame minima and maxima. */
static void ctx_range(frame_ctx *c, const double lo[SYNTH_EMG_NCHANNEL], const double hi[SYNTH_EMG_NCHANNEL])
{
    for (size_t k = 0; k < SYNTH_EMG_NCHANNEL; k++) {
        c->lo[k] = lo[k];
        /* A tension that moves by less than a millionth of F_max is constant: rounding must
         * not be stretched into a whole activation range. */
        c->span[k] = hi[k] - lo[k] > 1e-6 * c->fmax[k] ? hi[k] - lo[k] : 0.0;
    }
}

static void activation_of(const frame_ctx *c, const double F[SYNTH_EMG_NCHANNEL], double a[SYNTH_EMG_NCHANNEL])
{
    const double tonic = c->p->tonic;
    for (size_t k = 0; k < SYNTH_EMG_NCHANNEL; k++) {
        double x = c->span[k] > 0 ? (F[k] - c->lo[k]) / c->span[k] : 0.0;
        x = x < 0 ? 0 : x > 1 ? 1 : x; /* only rounding can leave [0, 1] */
        a[k] = tonic + (1.0 - tonic) * x;
    }
}

static void minmax_init(double lo[SYNTH_EMG_NCHANNEL], double hi[SYNTH_EMG_NCHANNEL])
{
    for (size_t k = 0; k < SYNTH_EMG_NCHANNEL; k++) {
        lo[k] = HUGE_VAL;
        hi[k] = -HUGE_VAL;
    }
}

static void minmax_add(const double F[SYNTH_EMG_NCHANNEL], double lo[SYNTH_EMG_NCHANNEL], double hi[SYNTH_EMG_NCHANNEL])
{
    for (size_t k = 0; k < SYNTH_EMG_NCHANNEL; k++) {
        lo[k] = F[k] < lo[k] ? F[k] : lo[k];
        hi[k] = F[k] > hi[k] ? F[k] : hi[k];
    }
}

int synth_emg_activation(const synth_emg_params *p, const synth_emg_truth *tr, double *activation,
                         double *force)
{
    if (!activation)
        return SYNTH_EMG_E_ARG;
    frame_ctx c;
    int rc = ctx_init(&c, p, tr);
    if (rc)
        return rc;
    double lo[SYNTH_EMG_NCHANNEL], hi[SYNTH_EMG_NCHANNEL];
    minmax_init(lo, hi);
    /* The tensions wait in the activation array until their range is known. */
    for (size_t f = 0; f < tr->n_frames; f++) {
        double *F = activation + f * SYNTH_EMG_NCHANNEL;
        rc = frame_force(&c, f, F);
        if (rc)
            return rc;
        minmax_add(F, lo, hi);
        if (force)
            memcpy(force + f * SYNTH_EMG_NCHANNEL, F, SYNTH_EMG_NCHANNEL * sizeof *F);
    }
    ctx_range(&c, lo, hi);
    for (size_t f = 0; f < tr->n_frames; f++) {
        double F[SYNTH_EMG_NCHANNEL];
        memcpy(F, activation + f * SYNTH_EMG_NCHANNEL, sizeof F);
        activation_of(&c, F, activation + f * SYNTH_EMG_NCHANNEL);
    }
    return SYNTH_EMG_OK;
}

/* ---- the carrier: splitmix64 and Box-Muller, one stream per channel --------------------- */
typedef struct gauss_stream {
    uint64_t s;
    int has_spare;
    double spare;
} gauss_stream;

static uint64_t splitmix_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static void gauss_seed(gauss_stream *g, uint64_t seed, size_t channel)
{
    /* Each channel starts from a mixed seed of its own, so its carrier does not depend on
     * how many channels are drawn. */
    uint64_t s = seed ^ (0xD1B54A32D192ED03ULL * (uint64_t)(channel + 1));
    g->s = splitmix_next(&s);
    g->has_spare = 0;
    g->spare = 0;
}

static double gauss_next(gauss_stream *g)
{
    if (g->has_spare) {
        g->has_spare = 0;
        return g->spare;
    }
    /* u1 in (0, 1] keeps the logarithm finite. */
    double u1 = (double)((splitmix_next(&g->s) >> 11) + 1) * (1.0 / 9007199254740992.0);
    double u2 = (double)(splitmix_next(&g->s) >> 11) * (1.0 / 9007199254740992.0);
    double r = sqrt(-2.0 * log(u1)), th = 6.283185307179586 * u2;
    g->spare = r * sin(th);
    g->has_spare = 1;
    return r * cos(th);
}

int synth_emg_write(const synth_emg_params *p, const synth_emg_truth *tr, size_t spf, uint64_t seed,
                    float *analog, size_t stride, size_t first)
{
    if (!analog || spf == 0 || first > stride || stride - first < SYNTH_EMG_NCHANNEL)
        return SYNTH_EMG_E_ARG;
    frame_ctx c;
    int rc = ctx_init(&c, p, tr);
    if (rc)
        return rc;
    /* Two passes over the tensions: the range, then the signal.  The range pass keeps the
     * tensions of the first SYNTH_EMG_KEEP_FRAMES frames (a pitch has about 400) on the stack
     * for the signal pass, so each frame's tensions are computed once and nothing is
     * allocated; a longer trial's later frames are evaluated again, to the same numbers (the
     * tensions are a pure function of the frame). */
    double kept[SYNTH_EMG_KEEP_FRAMES][SYNTH_EMG_NCHANNEL];
    double lo[SYNTH_EMG_NCHANNEL], hi[SYNTH_EMG_NCHANNEL], F[SYNTH_EMG_NCHANNEL];
    minmax_init(lo, hi);
    for (size_t f = 0; f < tr->n_frames; f++) {
        if ((rc = frame_force(&c, f, F)))
            return rc;
        minmax_add(F, lo, hi);
        if (f < SYNTH_EMG_KEEP_FRAMES)
            memcpy(kept[f], F, sizeof F);
    }
    ctx_range(&c, lo, hi);
    gauss_stream g[SYNTH_EMG_NCHANNEL];
    for (size_t m = 0; m < SYNTH_EMG_NCHANNEL; m++)
        gauss_seed(&g[m], seed, m);
    double a0[SYNTH_EMG_NCHANNEL], a1[SYNTH_EMG_NCHANNEL];
    activation_of(&c, kept[0], a0);
    for (size_t f = 0; f < tr->n_frames; f++) {
        if (f + 1 < tr->n_frames) {
            if (f + 1 < SYNTH_EMG_KEEP_FRAMES)
                memcpy(F, kept[f + 1], sizeof F);
            else if ((rc = frame_force(&c, f + 1, F)))
                return rc;
            activation_of(&c, F, a1);
        } else {
            memcpy(a1, a0, sizeof a1);
        }
        for (size_t j = 0; j < spf; j++) {
            double w = (double)j / (double)spf;
            float *o = analog + (f * spf + j) * stride + first;
            for (size_t m = 0; m < SYNTH_EMG_NCHANNEL; m++)
                o[m] = (float)(p->volts * ((1.0 - w) * a0[m] + w * a1[m]) * gauss_next(&g[m]));
        }
        memcpy(a0, a1, sizeof a0);
    }
    return SYNTH_EMG_OK;
}
