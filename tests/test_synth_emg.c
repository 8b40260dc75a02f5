/* test_synth_emg.c - synthetic EMG from the model's muscle forces (src/synth/synth_emg.h,
 * `pitchlab synth --emg`):
 * - the tensions: this file builds its own arm (MODEL.md 4-5 defaults typed here, landmarks
 *   read off the noise-free markers through the truth's trunk pose), runs
 *   dyn_lagrange_inverse on the truth, and compares the module's forces with them and its
 *   activations with the documented rule applied to them;
 * - the channels of synthesised trials (right- and left-handed, four pitch types), in
 *   memory and read back through the C3D reader, processed with src/sim/emg.h's envelope:
 *   Pearson r with the independent tension within a band around the r that the carrier and
 *   the window predict (derived below), and the envelope's scale = volts;
 * - determinism for a seed, a different carrier for another seed, channels other than the
 *   four untouched, no EMG channels without the emg option, a constant tension giving the
 *   tonic level;
 * - a truth longer than the frames the writer keeps between its passes: the same carrier;
 * - every error path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "c3d.h"
#include "dyn/lagrange.h"
#include "dyn/model.h"
#include "dyn/muscle.h"
#include "sim/emg.h"
#include "synth/synth.h"
#include "synth/synth_emg.h"
#include "testutil.h"

#define NQ SYNTH_NQ
#define NCH SYNTH_EMG_NCHANNEL
#define WINDOW 30u  /* SIM_EMG_DEFAULT_WINDOW, the dissertation's */
#define TONIC 0.05  /* synth_emg.h's documented default */
#define VOLTS 1.5e-3

#define assert_close(a, b, tol)                                                                       \
    do {                                                                                              \
        double a_ = (a), b_ = (b), t_ = (tol);                                                        \
        if (!(fabs(a_ - b_) <= t_))                                                                   \
            fail_msg("%s = %.12g, %s = %.12g, differ by %.3g > %.3g", #a, a_, #b, b_, fabs(a_ - b_), t_); \
    } while (0)

/* ---- the independent model --------------------------------------------------------------- */

static synth_cohort *make_cohort(size_t n, unsigned mask, uint64_t seed, int emg, double left)
{
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = n;
    o.type_mask = mask;
    o.pitches = 1;
    o.seed = seed;
    o.noise_m = 0.0;
    o.gap_probability = 0.0;
    o.left_fraction = left;
    o.emg = emg;
    synth_cohort *c = NULL;
    synth_error e;
    if (synth_cohort_alloc(&o, &c, &e) != SYNTH_OK)
        fail_msg("cohort: %s", e.message);
    return c;
}

static synth_trial *make_pitch(const synth_cohort *c, size_t p, int type)
{
    synth_trial *t = NULL;
    synth_error e;
    if (synth_trial_pitch(c, p, type, 1, &t, &e) != SYNTH_OK)
        fail_msg("pitch: %s", e.message);
    return t;
}

static size_t point_index(const synth_trial *t, const char *a, const char *b)
{
    for (size_t i = 0; i < synth_trial_npoints(t); i++) {
        const char *l = synth_trial_label(t, i);
        if (!strcmp(l, a) || (b && !strcmp(l, b)))
            return i;
    }
    fail_msg("no point %s", a);
    return 0;
}

/* R = Ry(tilt) Rx(-lean) Rz(rot) (MODEL.md 3), row-major. */
static void trunk_rotation(const double *q, double R[9])
{
    double ty = q[SYNTH_Q_TILT], lx = -q[SYNTH_Q_LEAN], rz = q[SYNTH_Q_ROTATION];
    double Y[9] = {cos(ty), 0, sin(ty), 0, 1, 0, -sin(ty), 0, cos(ty)};
    double X[9] = {1, 0, 0, 0, cos(lx), -sin(lx), 0, sin(lx), cos(lx)};
    double Z[9] = {cos(rz), -sin(rz), 0, sin(rz), cos(rz), 0, 0, 0, 1};
    double YX[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            YX[3 * r + c] = 0;
            for (int k = 0; k < 3; k++)
                YX[3 * r + c] += Y[3 * r + k] * X[3 * k + c];
        }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            R[3 * r + c] = 0;
            for (int k = 0; k < 3; k++)
                R[3 * r + c] += YX[3 * r + k] * Z[3 * k + c];
        }
}

/* Trial mean of a marker in the trunk frame, from the noise-free lab points (a left-hander's
 * mirrored back) and the truth's trunk pose. */
static void landmark(const synth_trial *t, size_t idx, int left, double out[3])
{
    size_t n = synth_trial_nframes(t);
    const double *pts = synth_trial_points(t), *q = synth_trial_q(t);
    double sum[3] = {0, 0, 0};
    for (size_t f = 0; f < n; f++) {
        const double *p = pts + (f * SYNTH_POINT_STRIDE + idx) * 3;
        double d[3] = {p[0] - q[f * NQ], (left ? -p[1] : p[1]) - q[f * NQ + 1], p[2] - q[f * NQ + 2]}, R[9];
        trunk_rotation(q + f * NQ, R);
        for (int r = 0; r < 3; r++)
            sum[r] += R[r] * d[0] + R[3 + r] * d[1] + R[6 + r] * d[2];
    }
    for (int r = 0; r < 3; r++)
        out[r] = sum[r] / (double)n;
}

typedef struct ref_trial {
    size_t n;
    double *force;   /* n x 4, N: dyn_lagrange_inverse's tension on this file's arm */
    double *act;     /* n x 4: the documented rule applied to force */
    synth_emg_truth tr; /* for the module, filled from the same truth */
} ref_trial;

/* The arm of MODEL.md 4-5 with the defaults of MODEL.md 5 and the schema (PCSA and rest
 * lengths of Holzbaur et al., sigma 35 N/cm^2, strains 0.5 and 0.1, v_max 10 rest lengths/s,
 * Hill 0.25, 1.8, 0.17, rest lengths scaled by L4 / 0.30 m), Clauser fractions of the
 * pitcher's body mass, and its tensions on every frame of the truth. */
static void reference(const synth_cohort *c, size_t pi, const synth_trial *t, ref_trial *out)
{
    const synth_pitcher *pp = synth_cohort_pitcher(c, pi);
    const synth_segments *sg = synth_trial_segments(t);
    dyn_model_arm_param a;
    memset(&a, 0, sizeof a);
    a.body_mass = pp->mass_kg;
    a.frac_trunk = 0.5070;
    a.frac_upper = 0.0263;
    a.frac_fore = 0.0161;
    a.frac_hand = 0.0065;
    a.trunk_length = sg->L[0];
    a.trunk_radius = sg->L[1];
    a.upper_radius = sg->L[2];
    a.upper_length = sg->L[3];
    a.fore_length = sg->L[4];
    a.fore_radius = sg->L[5];
    a.hand_length = sg->L[6];
    a.hand_radius = sg->L[7];
    memcpy(a.ghjc, sg->ghjc_trunk, sizeof a.ghjc);
    a.gravity[2] = -9.81;
    a.with_muscles = 1;
    static const double pcsa[5] = {8.2, 40.0, 25.0, 15.9, 11.9}, rest[5] = {0.270, 0.270, 0.181, 0.202, 0.140};
    for (size_t k = 0; k < 5; k++) {
        dyn_muscle_default_in in = {pcsa[k], rest[k] * sg->L[3] / 0.30, 35.0, 0.5, 0.1, 10.0, 0.25, 1.8, 0.17};
        assert_int_equal(dyn_muscle_defaults(&in, &a.muscle[k].law), DYN_MUSCLE_OK);
    }
    int left = pp->left;
    dyn_model_arm_landmarks lm = {
        .upper_length = sg->L[3],
        .infra_origin_offset = {-0.01, 0.08, -0.05},
        .biceps_insertion = 0.02,
        .triceps_insertion = 0.02,
        .deltoid_lateral = 0.01,
        .deltoid_fraction = 0.45,
        .pec_anterior = 0.01,
        .pec_fraction = 0.15,
        .infra_insertion = {-0.018, -0.018, 0.0},
    };
    landmark(t, point_index(t, left ? "LSAC" : "RSAC", NULL), left, lm.rsac);
    landmark(t, point_index(t, "CLAV", NULL), left, lm.clav);
    landmark(t, point_index(t, left ? "LSAA" : "RSAA", NULL), left, lm.rsaa);
    assert_int_equal(dyn_model_arm_attachments(&lm, &a), DYN_MODEL_OK);
    dyn_model m;
    assert_int_equal(dyn_model_arm_build(&a, &m), DYN_MODEL_OK);
    size_t n = out->n = synth_trial_nframes(t);
    out->force = malloc(n * NCH * sizeof *out->force);
    out->act = malloc(n * NCH * sizeof *out->act);
    assert_non_null(out->force);
    assert_non_null(out->act);
    const double *q = synth_trial_q(t), *qd = synth_trial_qdot(t);
    double lo[NCH], hi[NCH];
    for (size_t k = 0; k < NCH; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (size_t f = 0; f < n; f++) {
        /* accelerations by a forward difference: a tension is a function of l and ldot only */
        double qdd[NQ];
        size_t g = f + 1 < n ? f + 1 : f - 1;
        for (size_t i = 0; i < NQ; i++)
            qdd[i] = (qd[g * NQ + i] - qd[f * NQ + i]) * 250.0 * (g > f ? 1.0 : -1.0);
        dyn_lagrange_result r;
        assert_int_equal(dyn_lagrange_inverse(&m, q + f * NQ, qd + f * NQ, qdd, &r), DYN_LAGRANGE_OK);
        for (size_t k = 0; k < NCH; k++) {
            out->force[f * NCH + k] = r.force[k];
            lo[k] = fmin(lo[k], r.force[k]);
            hi[k] = fmax(hi[k], r.force[k]);
        }
    }
    for (size_t f = 0; f < n; f++)
        for (size_t k = 0; k < NCH; k++)
            out->act[f * NCH + k] = TONIC + (1.0 - TONIC) * (out->force[f * NCH + k] - lo[k]) / (hi[k] - lo[k]);
    memset(&out->tr, 0, sizeof out->tr);
    out->tr.n_frames = n;
    out->tr.rate_hz = synth_trial_rate(t);
    out->tr.q = q;
    out->tr.qdot = qd;
    memcpy(out->tr.L, sg->L, sizeof out->tr.L);
    memcpy(out->tr.mass_kg, sg->mass_kg, sizeof out->tr.mass_kg);
    memcpy(out->tr.ghjc, sg->ghjc_trunk, sizeof out->tr.ghjc);
    memcpy(out->tr.rsac, lm.rsac, sizeof lm.rsac);
    memcpy(out->tr.clav, lm.clav, sizeof lm.clav);
    memcpy(out->tr.rsaa, lm.rsaa, sizeof lm.rsaa);
}

static void ref_free(ref_trial *r)
{
    free(r->force);
    free(r->act);
}

/* ---- what the carrier and the window predict -------------------------------------------- */

/* A frame's envelope value under a constant activation a is volts a sqrt(S), S the mean of
 * the spf moving-RMS squares of the frame, each the mean of w squared unit normals; window j
 * and window i share w - |i - j| samples, so
 *     var S = 2 / (w spf)^2 * sum over i, j < spf of (w - |i - j|),
 * and by the delta method the relative sampling error of sqrt(S) is sigma = sqrt(var S) / 2
 * (0.126 for w = 30, spf = 4). */
static double carrier_sigma(size_t w, size_t spf)
{
    double s = 0;
    for (size_t i = 0; i < spf; i++)
        for (size_t j = 0; j < spf; j++) {
            double d = (double)(i > j ? i - j : j - i);
            s += d < (double)w ? (double)w - d : 0.0;
        }
    return 0.5 * sqrt(2.0 * s) / ((double)w * (double)spf);
}

/* The noise-free envelope: the activation interpolated to the analog rate as synth_emg.h
 * says, its squares averaged over the centred window (cut at the ends), square-rooted and
 * averaged per frame. */
static void smooth_activation(const double *act, size_t n, size_t ch, size_t spf, size_t w, double *out)
{
    size_t ns = n * spf;
    double *a2 = malloc(ns * sizeof *a2), *rms = malloc(ns * sizeof *rms);
    assert_non_null(a2);
    assert_non_null(rms);
    for (size_t k = 0; k < ns; k++) {
        size_t f = k / spf;
        double x = (double)(k % spf) / (double)spf, a0 = act[f * NCH + ch];
        double a1 = f + 1 < n ? act[(f + 1) * NCH + ch] : a0, a = (1 - x) * a0 + x * a1;
        a2[k] = a * a;
    }
    for (size_t k = 0; k < ns; k++) {
        size_t lo = k >= w / 2 ? k - w / 2 : 0, hi = k + w - w / 2;
        if (hi > ns)
            hi = ns;
        double s = 0;
        for (size_t j = lo; j < hi; j++)
            s += a2[j];
        rms[k] = sqrt(s / (double)(hi - lo));
    }
    for (size_t f = 0; f < n; f++) {
        double s = 0;
        for (size_t j = 0; j < spf; j++)
            s += rms[f * spf + j];
        out[f] = s / (double)spf;
    }
    free(a2);
    free(rms);
}

static double mean_of(const double *x, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += x[i];
    return s / (double)n;
}

static double pearson(const double *x, const double *y, size_t n)
{
    double mx = mean_of(x, n), my = mean_of(y, n), sxy = 0, sxx = 0, syy = 0;
    for (size_t i = 0; i < n; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    return sxy / sqrt(sxx * syy);
}

/* Checks one channel's EMG (spf samples per frame, `stride` channels, column `col`) against
 * the reference: with e = envelope, s = the noise-free envelope / volts and F the tension,
 *     e = volts s (1 + d),  d independent of the motion with SD sigma,
 * so E r(e, F) = r(s, F) sd(s) / sqrt(var s + sigma^2 mean(s^2)).  The sample r wanders
 * about that by about (1 - r^2) / sqrt(n_eff), n_eff = n spf / w frames of independent
 * noise; the test allows 5 of those.  The envelope's scale: mean e / (volts s) is
 * E sqrt(S) = 1 - sigma^2 / 2 to second order, within 5 sigma / sqrt(n_eff).
 * Returns r. */
static double check_channel(const ref_trial *ref, const float *analog, size_t stride, size_t col, size_t ch,
                            size_t spf, double *r_pred_out)
{
    size_t n = ref->n, ns = n * spf;
    double *raw = malloc(ns * sizeof *raw), *env = malloc(n * sizeof *env), *s = malloc(n * sizeof *s),
           *F = malloc(n * sizeof *F);
    assert_non_null(raw);
    assert_non_null(env);
    assert_non_null(s);
    assert_non_null(F);
    for (size_t k = 0; k < ns; k++)
        raw[k] = analog[k * stride + col];
    assert_int_equal(sim_emg_envelope(raw, ns, 0.0, 1.0, 1.0, WINDOW, spf, n, env), SIM_EMG_OK);
    for (size_t f = 0; f < n; f++)
        F[f] = ref->force[f * NCH + ch];
    smooth_activation(ref->act, n, ch, spf, WINDOW, s);
    double r;
    assert_int_equal(sim_emg_pearson(env, F, n, &r, NULL), SIM_EMG_OK);
    double sigma = carrier_sigma(WINDOW, spf), ms = mean_of(s, n), ms2 = 0;
    for (size_t f = 0; f < n; f++)
        ms2 += s[f] * s[f] / (double)n;
    double vs = ms2 - ms * ms;
    double r_pred = pearson(s, F, n) * sqrt(vs) / sqrt(vs + sigma * sigma * ms2);
    double n_eff = (double)ns / WINDOW, se = (1.0 - r_pred * r_pred) / sqrt(n_eff);
    if (!(fabs(r - r_pred) <= 5.0 * se))
        fail_msg("channel %zu: r = %.4f, predicted %.4f +- %.4f", ch, r, r_pred, 5.0 * se);
    double ratio = 0;
    for (size_t f = 0; f < n; f++)
        ratio += env[f] / (VOLTS * s[f]) / (double)n;
    assert_close(ratio, 1.0 - 0.5 * sigma * sigma, 5.0 * sigma / sqrt(n_eff));
    free(raw);
    free(env);
    free(s);
    free(F);
    *r_pred_out = r_pred;
    return r;
}

/* ---- tests ------------------------------------------------------------------------------- */

static void test_strerror(void **state)
{
    (void)state;
    for (int i = 0; i < SYNTH_EMG_NSTATUS; i++) {
        assert_non_null(synth_emg_strerror(i));
        for (int j = 0; j < i; j++)
            assert_string_not_equal(synth_emg_strerror(i), synth_emg_strerror(j));
    }
    assert_string_equal(synth_emg_strerror(-1), "synth_emg: unknown status");
    assert_string_equal(synth_emg_strerror(SYNTH_EMG_NSTATUS), "synth_emg: unknown status");
}

/* The module's tensions are this file's, its activations the documented rule. */
static void test_forces_and_activation(void **state)
{
    (void)state;
    synth_cohort *c = make_cohort(3, (1u << SYNTH_FF) | (1u << SYNTH_CB), 21, 0, 0.4);
    synth_emg_params p;
    synth_emg_params_default(&p);
    assert_close(p.tonic, TONIC, 0);
    assert_close(p.volts, VOLTS, 0);
    for (size_t pi = 0; pi < 3; pi++)
        for (int type = SYNTH_FF; type <= SYNTH_CB; type++) {
            synth_trial *t = make_pitch(c, pi, type);
            ref_trial ref;
            reference(c, pi, t, &ref);
            size_t n = ref.n;
            double *a = malloc(n * NCH * sizeof *a), *F = malloc(n * NCH * sizeof *F);
            assert_int_equal(synth_emg_activation(&p, &ref.tr, a, F), SYNTH_EMG_OK);
            for (size_t k = 0; k < NCH; k++) {
                double amin = 2, amax = -1;
                for (size_t f = 0; f < n; f++) {
                    double want = ref.force[f * NCH + k];
                    assert_close(F[f * NCH + k], want, 1e-9 * fmax(1.0, fabs(want)));
                    assert_close(a[f * NCH + k], ref.act[f * NCH + k], 1e-9);
                    amin = fmin(amin, a[f * NCH + k]);
                    amax = fmax(amax, a[f * NCH + k]);
                }
                assert_close(amin, TONIC, 1e-12);
                assert_close(amax, 1.0, 1e-12);
            }
            /* the tensions are optional output */
            assert_int_equal(synth_emg_activation(&p, &ref.tr, a, NULL), SYNTH_EMG_OK);
            assert_close(a[7], ref.act[7], 1e-9);
            /* given accelerations instead of the module's differences: the same tensions */
            double *qdd = calloc(n * NQ, sizeof *qdd);
            ref.tr.qddot = qdd;
            assert_int_equal(synth_emg_activation(&p, &ref.tr, a, F), SYNTH_EMG_OK);
            for (size_t i = 0; i < n * NCH; i += 37)
                assert_close(F[i], ref.force[i], 1e-9 * fmax(1.0, fabs(ref.force[i])));
            free(qdd);
            free(a);
            free(F);
            ref_free(&ref);
            synth_trial_free(t);
        }
    synth_cohort_free(c);
}

/* The synthesised channels against the independent tensions, in memory. */
static void test_synth_channels_correlate(void **state)
{
    (void)state;
    synth_cohort *c = make_cohort(4, (1u << SYNTH_FF) | (1u << SYNTH_CB) | (1u << SYNTH_SL) | (1u << SYNTH_CH),
                                  7, 1, 0.5);
    double worst = 1, worst_pred = 1;
    size_t lefties = 0;
    for (size_t pi = 0; pi < 4; pi++) {
        lefties += (size_t)synth_cohort_pitcher(c, pi)->left;
        for (int type = SYNTH_FF; type <= SYNTH_CH; type++) {
            synth_trial *t = make_pitch(c, pi, type);
            assert_int_equal(synth_trial_nanalog(t), 10);
            static const char *const labels[NCH] = {"Biceps", "Triceps", "Deltoid", "PecMajor"};
            for (size_t k = 0; k < NCH; k++)
                assert_string_equal(synth_trial_analog_label(t, 6 + k), labels[k]);
            ref_trial ref;
            reference(c, pi, t, &ref);
            for (size_t k = 0; k < NCH; k++) {
                double rp, r = check_channel(&ref, synth_trial_analog(t), 10, 6 + k, k,
                                             synth_trial_analog_per_frame(t), &rp);
                worst = fmin(worst, r);
                worst_pred = fmin(worst_pred, rp);
            }
            ref_free(&ref);
            synth_trial_free(t);
        }
    }
    assert_true(lefties >= 1 && lefties <= 3);
    print_message("lowest r(envelope, force) %.4f, lowest predicted %.4f\n", worst, worst_pred);
    /* The activation spans [tonic, 1] in every trial, so the carrier leaves r high. */
    assert_true(worst_pred > 0.9);
    assert_true(worst > 0.9);
    synth_cohort_free(c);
}

/* The same through a C3D file and the reader (float storage, scale 1). */
static void test_through_c3d(void **state)
{
    (void)state;
    char dir[256], path[320];
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "synth_emg"), 0);
    synth_cohort *c = make_cohort(2, 1u << SYNTH_FF, 3, 1, 0.0);
    synth_trial *t = make_pitch(c, 1, SYNTH_FF);
    snprintf(path, sizeof path, "%s/trial.c3d", dir);
    synth_error e;
    assert_int_equal(synth_trial_write_c3d(t, path, &e), SYNTH_OK);
    c3d_file *f = NULL;
    c3d_error ce;
    assert_int_equal(c3d_open_path(path, NULL, &f, &ce), 0);
    const c3d_info *info = c3d_get_info(f);
    assert_int_equal(info->n_analog, 10);
    assert_int_equal(info->analog_samples, 4);
    assert_int_equal(c3d_analog_sample_count(f), synth_trial_nframes(t) * 4);
    const c3d_analog_channel *chan = c3d_analog_channels(f);
    assert_string_equal(chan[6].label, "Biceps");
    assert_string_equal(chan[9].label, "PecMajor");
    assert_string_equal(chan[7].units, "V");
    ref_trial ref;
    reference(c, 1, t, &ref);
    const float *sc = c3d_analog_scaled(f);
    for (size_t k = 0; k < NCH; k++) {
        double rp, r = check_channel(&ref, sc, info->n_analog, 6 + k, k, info->analog_samples, &rp);
        assert_true(r > 0.9);
    }
    ref_free(&ref);
    c3d_close(f);
    synth_trial_free(t);
    synth_cohort_free(c);
    assert_int_equal(tu_rmtree(dir), 0);
}

/* A seed gives one signal; another seed another; other channels stay; no --emg, no EMG. */
static void test_determinism(void **state)
{
    (void)state;
    synth_cohort *c = make_cohort(2, 1u << SYNTH_CB, 11, 1, 0.0);
    synth_trial *t1 = make_pitch(c, 0, SYNTH_CB), *t2 = make_pitch(c, 0, SYNTH_CB);
    size_t n = synth_trial_nframes(t1), ns = n * 4;
    assert_memory_equal(synth_trial_analog(t1), synth_trial_analog(t2), ns * 10 * sizeof(float));
    ref_trial ref;
    reference(c, 0, t1, &ref);
    synth_emg_params p;
    synth_emg_params_default(&p);
    float *b1 = malloc(ns * 7 * sizeof *b1), *b2 = malloc(ns * 7 * sizeof *b2), *b3 = malloc(ns * 7 * sizeof *b3);
    for (size_t i = 0; i < ns * 7; i++)
        b1[i] = b2[i] = b3[i] = -123.25f;
    assert_int_equal(synth_emg_write(&p, &ref.tr, 4, 0x5eedULL, b1, 7, 2), SYNTH_EMG_OK);
    assert_int_equal(synth_emg_write(&p, &ref.tr, 4, 0x5eedULL, b2, 7, 2), SYNTH_EMG_OK);
    assert_int_equal(synth_emg_write(&p, &ref.tr, 4, 0x5eeeULL, b3, 7, 2), SYNTH_EMG_OK);
    assert_memory_equal(b1, b2, ns * 7 * sizeof *b1);
    size_t same = 0;
    for (size_t k = 0; k < ns; k++) {
        for (size_t col = 0; col < 7; col++)
            if (col < 2 || col > 5)
                assert_true(b1[k * 7 + col] == -123.25f);
        for (size_t m = 0; m < NCH; m++) {
            same += b1[k * 7 + 2 + m] == b3[k * 7 + 2 + m];
            /* the channels carry different noise from one another */
            if (m)
                assert_true(b1[k * 7 + 2 + m] != b1[k * 7 + 2]);
        }
    }
    assert_true(same < ns / 100);
    /* The carrier is a unit normal: the sum of (emg / (volts a))^2 over the trial is a
     * chi-square with 4 ns degrees of freedom, the mean within 5 SD sqrt(2 / (4 ns)). */
    double s2 = 0, s4 = 0;
    for (size_t k = 0; k < ns; k++) {
        size_t f = k / 4;
        double x = (double)(k % 4) / 4.0;
        for (size_t m = 0; m < NCH; m++) {
            double a0 = ref.act[f * NCH + m], a1 = f + 1 < n ? ref.act[(f + 1) * NCH + m] : a0;
            double z = b1[k * 7 + 2 + m] / (VOLTS * ((1 - x) * a0 + x * a1));
            s2 += z * z;
            s4 += z * z * z * z;
        }
    }
    double dof = 4.0 * (double)ns;
    assert_close(s2 / dof, 1.0, 5.0 * sqrt(2.0 / dof));
    assert_close(s4 / dof, 3.0, 5.0 * sqrt(96.0 / dof)); /* E z^4 = 3, var z^4 = 96 */
    /* the same trial without --emg carries only the plate, with the same plate samples */
    synth_cohort *c0 = make_cohort(2, 1u << SYNTH_CB, 11, 0, 0.0);
    synth_trial *t0 = make_pitch(c0, 0, SYNTH_CB);
    assert_int_equal(synth_trial_nanalog(t0), 6);
    assert_null(synth_trial_analog_label(t0, 6));
    for (size_t k = 0; k < ns; k++)
        assert_memory_equal(synth_trial_analog(t0) + k * 6, synth_trial_analog(t1) + k * 10, 6 * sizeof(float));
    free(b1);
    free(b2);
    free(b3);
    ref_free(&ref);
    synth_trial_free(t0);
    synth_trial_free(t1);
    synth_trial_free(t2);
    synth_cohort_free(c0);
    synth_cohort_free(c);
}

/* A motionless arm: constant tensions give the tonic level alone. */
static void test_constant_tension(void **state)
{
    (void)state;
    enum { N = 40 };
    double q[N * NQ], qd[N * NQ];
    for (size_t f = 0; f < N; f++)
        for (size_t i = 0; i < NQ; i++) {
            q[f * NQ + i] = 0.31 + 0.07 * (double)i;
            qd[f * NQ + i] = 0.0;
        }
    synth_emg_truth tr = {.n_frames = N, .rate_hz = 250.0, .q = q, .qdot = qd,
                          .L = {0.52, 0.17, 0.038, 0.35, 0.27, 0.029, 0.20, 0.029},
                          .mass_kg = {45.1, 2.34, 1.43, 0.58},
                          .ghjc = {0.0, -0.18, 0.14},
                          .rsac = {0.0, -0.17, 0.195},
                          .clav = {0.09, 0.0, 0.11},
                          .rsaa = {-0.045, -0.2, 0.18}};
    synth_emg_params p;
    synth_emg_params_default(&p);
    double a[N * NCH], F[N * NCH];
    assert_int_equal(synth_emg_activation(&p, &tr, a, F), SYNTH_EMG_OK);
    for (size_t i = 0; i < N * NCH; i++) {
        assert_close(a[i], TONIC, 0);
        assert_close(F[i], F[i % NCH], 0);
    }
    float out[N * 4 * NCH];
    assert_int_equal(synth_emg_write(&p, &tr, 4, 99, out, NCH, 0), SYNTH_EMG_OK);
    double s2 = 0;
    for (size_t i = 0; i < N * 4 * NCH; i++)
        s2 += (double)out[i] * out[i];
    /* RMS volts x tonic: a chi-square with 640 degrees of freedom, within 5 SD */
    assert_close(sqrt(s2 / (N * 4 * NCH)) / (VOLTS * TONIC), 1.0, 5.0 * sqrt(0.5 / (N * 4 * NCH)));
    /* one frame: its value held */
    tr.n_frames = 1;
    assert_int_equal(synth_emg_write(&p, &tr, 3, 99, out, NCH, 0), SYNTH_EMG_OK);
    assert_int_equal(synth_emg_activation(&p, &tr, a, NULL), SYNTH_EMG_OK);
    assert_close(a[2], TONIC, 0);
}

/* A truth longer than the frames synth_emg_write keeps between its passes (1,024): a pitch
 * repeated four times.  The carrier is one stream per channel whatever the truth, so the
 * signal divided by volts times the interpolated activation (synth_emg_activation's, which
 * test_forces_and_activation checks against this file's own arm) must give, sample by
 * sample, the carrier that a constant tension of the same length gives divided by volts
 * times the tonic level: past frame 1,024 as before it. */
static void test_long_truth(void **state)
{
    (void)state;
    synth_cohort *c = make_cohort(1, 1u << SYNTH_FF, 5, 0, 0.0);
    synth_trial *t = make_pitch(c, 0, SYNTH_FF);
    ref_trial ref;
    reference(c, 0, t, &ref);
    const size_t reps = 4, n = reps * ref.n, ns = n * 4;
    assert_true(n > 1100);
    double *q = malloc(n * NQ * sizeof *q), *qd = malloc(n * NQ * sizeof *qd), *qc = malloc(n * NQ * sizeof *qc);
    double *qdc = calloc(n * NQ, sizeof *qdc), *a = malloc(n * NCH * sizeof *a);
    float *out = malloc(ns * NCH * sizeof *out), *outc = malloc(ns * NCH * sizeof *outc);
    assert_non_null(q && qd && qc && qdc && a && out && outc);
    for (size_t r = 0; r < reps; r++) {
        memcpy(q + r * ref.n * NQ, ref.tr.q, ref.n * NQ * sizeof *q);
        memcpy(qd + r * ref.n * NQ, ref.tr.qdot, ref.n * NQ * sizeof *qd);
    }
    for (size_t i = 0; i < n * NQ; i++)
        qc[i] = q[i % NQ];
    synth_emg_truth tl = ref.tr, tc = ref.tr;
    tl.n_frames = tc.n_frames = n;
    tl.q = q;
    tl.qdot = qd;
    tc.q = qc;
    tc.qdot = qdc;
    synth_emg_params p;
    synth_emg_params_default(&p);
    assert_int_equal(synth_emg_activation(&p, &tl, a, NULL), SYNTH_EMG_OK);
    assert_int_equal(synth_emg_write(&p, &tl, 4, 77, out, NCH, 0), SYNTH_EMG_OK);
    assert_int_equal(synth_emg_write(&p, &tc, 4, 77, outc, NCH, 0), SYNTH_EMG_OK);
    for (size_t k = 0; k < ns; k++) {
        size_t f = k / 4;
        double x = (double)(k % 4) / 4.0;
        for (size_t m = 0; m < NCH; m++) {
            double a0 = a[f * NCH + m], a1 = f + 1 < n ? a[(f + 1) * NCH + m] : a0;
            double z = out[k * NCH + m] / (VOLTS * ((1 - x) * a0 + x * a1));
            double zc = outc[k * NCH + m] / (VOLTS * TONIC);
            assert_close(z, zc, 1e-6 * fmax(1.0, fabs(zc)));
        }
    }
    free(q);
    free(qd);
    free(qc);
    free(qdc);
    free(a);
    free(out);
    free(outc);
    ref_free(&ref);
    synth_trial_free(t);
    synth_cohort_free(c);
}

static void test_errors(void **state)
{
    (void)state;
    enum { N = 12 };
    double q[N * NQ], qd[N * NQ];
    for (size_t f = 0; f < N; f++)
        for (size_t i = 0; i < NQ; i++) {
            q[f * NQ + i] = 0.2 + 0.05 * (double)i + 0.01 * (double)f;
            qd[f * NQ + i] = 0.4;
        }
    const synth_emg_truth good = {.n_frames = N, .rate_hz = 250.0, .q = q, .qdot = qd,
                                  .L = {0.52, 0.17, 0.038, 0.35, 0.27, 0.029, 0.20, 0.029},
                                  .mass_kg = {45.1, 2.34, 1.43, 0.58},
                                  .ghjc = {0.0, -0.18, 0.14},
                                  .rsac = {0.0, -0.17, 0.195},
                                  .clav = {0.09, 0.0, 0.11},
                                  .rsaa = {-0.045, -0.2, 0.18}};
    synth_emg_params p0;
    synth_emg_params_default(&p0);
    double a[N * NCH];
    float out[N * 2 * 6];
    assert_int_equal(synth_emg_activation(&p0, &good, a, NULL), SYNTH_EMG_OK);
    assert_int_equal(synth_emg_write(&p0, &good, 2, 1, out, 6, 2), SYNTH_EMG_OK);
    /* arguments */
    assert_int_equal(synth_emg_activation(NULL, &good, a, NULL), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_activation(&p0, NULL, a, NULL), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_activation(&p0, &good, NULL, NULL), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(NULL, &good, 2, 1, out, 6, 2), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(&p0, NULL, 2, 1, out, 6, 2), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(&p0, &good, 2, 1, NULL, 6, 2), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(&p0, &good, 0, 1, out, 6, 2), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(&p0, &good, 2, 1, out, 6, 3), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(&p0, &good, 2, 1, out, 3, 0), SYNTH_EMG_E_ARG);
    assert_int_equal(synth_emg_write(&p0, &good, 2, 1, out, 6, 7), SYNTH_EMG_E_ARG);
    synth_emg_truth tr = good;
    tr.n_frames = 0;
    assert_int_equal(synth_emg_activation(&p0, &tr, a, NULL), SYNTH_EMG_E_ARG);
    tr = good;
    tr.q = NULL;
    assert_int_equal(synth_emg_activation(&p0, &tr, a, NULL), SYNTH_EMG_E_ARG);
    tr = good;
    tr.qdot = NULL;
    assert_int_equal(synth_emg_write(&p0, &tr, 2, 1, out, 6, 2), SYNTH_EMG_E_ARG);
    /* truth out of range */
    struct { double *field; double value; } bad_truth[] = {
        {&tr.rate_hz, 0.0}, {&tr.rate_hz, NAN}, {&tr.rate_hz, INFINITY}, {&tr.L[0], 0.0},
        {&tr.L[3], -0.3}, {&tr.L[7], NAN}, {&tr.mass_kg[0], 0.0}, {&tr.mass_kg[2], INFINITY},
        {&tr.ghjc[1], NAN}, {&tr.rsac[2], INFINITY}, {&tr.clav[0], NAN}, {&tr.rsaa[1], NAN},
    };
    for (size_t i = 0; i < sizeof bad_truth / sizeof bad_truth[0]; i++) {
        tr = good;
        *bad_truth[i].field = bad_truth[i].value;
        if (synth_emg_activation(&p0, &tr, a, NULL) != SYNTH_EMG_E_RANGE)
            fail_msg("bad truth %zu accepted", i);
    }
    /* a non-finite state at one frame (q, qdot, or given qddot) */
    double qb[N * NQ], qdd[N * NQ];
    memcpy(qb, q, sizeof qb);
    qb[5 * NQ + 9] = NAN;
    tr = good;
    tr.q = qb;
    assert_int_equal(synth_emg_activation(&p0, &tr, a, NULL), SYNTH_EMG_E_RANGE);
    assert_int_equal(synth_emg_write(&p0, &tr, 2, 1, out, 6, 2), SYNTH_EMG_E_RANGE);
    memset(qdd, 0, sizeof qdd);
    qdd[N * NQ - 1] = INFINITY;
    tr = good;
    tr.qddot = qdd;
    assert_int_equal(synth_emg_activation(&p0, &tr, a, NULL), SYNTH_EMG_E_RANGE);
    /* parameters out of range */
    synth_emg_params p;
    struct { double *field; double value; } bad_param[] = {
        {&p.pcsa_cm2[1], 0.0},  {&p.pcsa_cm2[4], NAN},     {&p.rest_m[0], 0.0},
        {&p.rest_m[3], INFINITY}, {&p.rest_reference_m, -0.3}, {&p.sigma_n_cm2, 0.0},
        {&p.passive_strain, 0.0}, {&p.active_strain, -0.1}, {&p.vmax_rest_per_s, 0.0},
        {&p.hill_short, 0.0},   {&p.hill_len_max, 0.9},    {&p.hill_len, NAN},
        {&p.biceps_insertion, NAN}, {&p.triceps_insertion, INFINITY}, {&p.deltoid_lateral, NAN},
        {&p.deltoid_fraction, NAN}, {&p.pec_anterior, NAN}, {&p.pec_fraction, INFINITY},
        {&p.infra_origin_offset[1], NAN}, {&p.infra_insertion[0], NAN}, {&p.gravity, -9.81},
        {&p.tonic, -0.01},      {&p.tonic, 1.0},           {&p.volts, 0.0}, {&p.volts, NAN},
    };
    for (size_t i = 0; i < sizeof bad_param / sizeof bad_param[0]; i++) {
        p = p0;
        *bad_param[i].field = bad_param[i].value;
        if (synth_emg_activation(&p, &good, a, NULL) != SYNTH_EMG_E_RANGE)
            fail_msg("bad parameter %zu accepted", i);
        if (synth_emg_write(&p, &good, 2, 1, out, 6, 2) != SYNTH_EMG_E_RANGE)
            fail_msg("bad parameter %zu accepted by write", i);
    }
    /* the arm refuses a segment whose inertia overflows */
    tr = good;
    tr.L[3] = 1e200;
    assert_int_equal(synth_emg_activation(&p0, &tr, a, NULL), SYNTH_EMG_E_MODEL);
    assert_int_equal(synth_emg_write(&p0, &tr, 2, 1, out, 6, 2), SYNTH_EMG_E_MODEL);
    /* the deltoid's origin on its insertion at frame 0 (all angles 0: the humerus frame is
     * the trunk frame at the GHJC): its length has no derivative there */
    double qz[N * NQ];
    memset(qz, 0, sizeof qz);
    for (size_t f = 1; f < N; f++)
        for (size_t i = 0; i < NQ; i++)
            qz[f * NQ + i] = q[f * NQ + i];
    tr = good;
    tr.q = qz;
    tr.rsac[0] = good.ghjc[0];
    tr.rsac[1] = good.ghjc[1] - p0.deltoid_lateral;
    tr.rsac[2] = good.ghjc[2] - p0.deltoid_fraction * good.L[3];
    assert_int_equal(synth_emg_activation(&p0, &tr, a, NULL), SYNTH_EMG_E_DYNAMICS);
    assert_int_equal(synth_emg_write(&p0, &tr, 2, 1, out, 6, 2), SYNTH_EMG_E_DYNAMICS);
    /* ... and at the last frame only */
    memcpy(qz, q, sizeof qz);
    memset(qz + (N - 1) * NQ, 0, NQ * sizeof *qz);
    assert_int_equal(synth_emg_write(&p0, &tr, 2, 1, out, 6, 2), SYNTH_EMG_E_DYNAMICS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_forces_and_activation),
        cmocka_unit_test(test_synth_channels_correlate),
        cmocka_unit_test(test_through_c3d),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_constant_tension),
        cmocka_unit_test(test_long_truth),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
