/* test_emg.c - EMG processing (src/sim/emg.c, MODEL.md 8): a sinusoidal carrier under a
 * known envelope, whose moving RMS must recover envelope / sqrt(2) within a bound derived
 * here; edge windows, resampling and normalisation by hand; the Hill factor against
 * dyn_muscle_alpha and the moment's sign against dyn_lagrange_inverse's muscle_q; Pearson
 * r against a one-pass formula; every error path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/lagrange.h"
#include "dyn/muscle.h"
#include "dyn_fixtures.h"
#include "sim/emg.h"

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

static const double TWO_PI = 6.283185307179586;

static double envelope(double t)
{
    return 0.8 + 0.55 * sin(TWO_PI * 1.3 * t + 0.4) + 0.2 * cos(TWO_PI * 0.45 * t);
}

/* Carrier of period P samples under envelope A: over any window of whole periods
 * (P >= 3) the carrier's squares average exactly 1/2, so
 *   rms^2 - A_k^2 / 2 = mean over the window of (A_j^2 - A_k^2) s_j^2,
 * which is at most D_k / 2 in magnitude, D_k = max over the window |A_j^2 - A_k^2|.
 * Then |rms - A_k / sqrt 2| <= (D_k / 2) / (A_k / sqrt 2). */
static void test_envelope_recovery(void **state)
{
    (void)state;
    enum { N = 3000, P = 10, W = 30 };
    const double fs = 1000.0;
    double *x = malloc(N * sizeof *x), *rms = malloc(N * sizeof *rms);
    for (size_t k = 0; k < N; k++)
        x[k] = envelope(k / fs) * sin(TWO_PI * (double)k / P + 0.37);
    assert_int_equal(sim_emg_moving_rms(x, N, W, rms), SIM_EMG_OK);
    double worst_ratio = 0;
    for (size_t k = W / 2; k + W - W / 2 <= N; k++) {
        const double ak = envelope(k / fs);
        double d = 0;
        for (size_t j = k - W / 2; j < k - W / 2 + W; j++)
            d = fmax(d, fabs(envelope(j / fs) * envelope(j / fs) - ak * ak));
        const double bound = (0.5 * d) / (ak / sqrt(2.0)) + 1e-12;
        const double err = fabs(rms[k] - ak / sqrt(2.0));
        assert_true(err <= bound);
        worst_ratio = fmax(worst_ratio, err / bound);
    }
    print_message("worst error / derived bound: %.3f\n", worst_ratio);
    /* The bound is not loose by orders of magnitude. */
    assert_true(worst_ratio > 0.05);

    /* Rectification does not change the RMS. */
    double *y = malloc(N * sizeof *y), *ry = malloc(N * sizeof *ry);
    assert_int_equal(sim_emg_rectify(x, N, y), SIM_EMG_OK);
    assert_int_equal(sim_emg_moving_rms(y, N, W, ry), SIM_EMG_OK);
    for (size_t k = 0; k < N; k++) assert_close(ry[k], rms[k], 1e-14);
    free(x);
    free(rms);
    free(y);
    free(ry);
}

static void test_rms_edges(void **state)
{
    (void)state;
    const double x[7] = {1.5, -2.0, 3.0, NAN, 0.5, -1.25, 2.5};
    double out[7];
    /* window 4: half 2, sample k covers k-2 .. k+1 */
    assert_int_equal(sim_emg_moving_rms(x, 7, 4, out), SIM_EMG_OK);
    assert_close(out[0], sqrt((2.25 + 4.0) / 2), 1e-15);
    assert_close(out[1], sqrt((2.25 + 4.0 + 9.0) / 3), 1e-15);
    assert_close(out[2], sqrt((2.25 + 4.0 + 9.0) / 3), 1e-15); /* NaN left out */
    assert_close(out[3], sqrt((4.0 + 9.0 + 0.25) / 3), 1e-15);
    assert_close(out[6], sqrt((0.25 + 1.5625 + 6.25) / 3), 1e-15);
    /* window 3 (odd): k-1 .. k+1 */
    assert_int_equal(sim_emg_moving_rms(x, 7, 3, out), SIM_EMG_OK);
    assert_close(out[5], sqrt((0.25 + 1.5625 + 6.25) / 3), 1e-15);
    assert_close(out[6], sqrt((1.5625 + 6.25) / 2), 1e-15);
    /* window = n is allowed; one longer is a status */
    assert_int_equal(sim_emg_moving_rms(x, 7, 7, out), SIM_EMG_OK);
    assert_int_equal(sim_emg_moving_rms(x, 7, 8, out), SIM_EMG_EWINDOW);
    assert_int_equal(sim_emg_moving_rms(x, 7, 0, out), SIM_EMG_EWINDOW);
    assert_int_equal(sim_emg_moving_rms(NULL, 7, 3, out), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_moving_rms(x, 0, 3, out), SIM_EMG_EINVAL);
    const double nn[3] = {NAN, NAN, NAN};
    assert_int_equal(sim_emg_moving_rms(nn, 3, 1, out), SIM_EMG_OK);
    assert_true(isnan(out[1]));
}

static void test_volts_resample_normalise(void **state)
{
    (void)state;
    const double raw[10] = {2048, 2100, 1990, 2300, 2048, 1800, NAN, 2222, 2001, 2500};
    double v[10], fr[3];
    assert_int_equal(sim_emg_volts(raw, 10, 2048.0, 0.000244, 1.5, v), SIM_EMG_OK);
    assert_close(v[1], 52 * 0.000244 * 1.5, 1e-15);
    assert_close(v[5], -248 * 0.000244 * 1.5, 1e-15);
    assert_int_equal(sim_emg_volts(raw, 10, NAN, 1, 1, v), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_volts(raw, 0, 0, 1, 1, v), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_rectify(NULL, 3, v), SIM_EMG_EINVAL);

    const double a[10] = {1, 2, 3, 4, 5, 6, NAN, 8, 9, 10};
    assert_int_equal(sim_emg_resample(a, 10, 3, 3, fr), SIM_EMG_OK); /* sample 9 belongs to frame 3 */
    assert_close(fr[0], 2.0, 0);
    assert_close(fr[1], 5.0, 0);
    assert_close(fr[2], 8.5, 0);
    assert_int_equal(sim_emg_resample(a, 10, 3, 4, fr), SIM_EMG_ESHORT);
    assert_int_equal(sim_emg_resample(a, 10, 0, 3, fr), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_resample(a, 10, 3, 0, fr), SIM_EMG_EINVAL);
    const double nn[2] = {NAN, NAN};
    assert_int_equal(sim_emg_resample(nn, 2, 2, 1, fr), SIM_EMG_OK);
    assert_true(isnan(fr[0]));

    double m;
    assert_int_equal(sim_emg_max(a, 10, &m), SIM_EMG_OK);
    assert_close(m, 10, 0);
    const double neg[3] = {-3.5, NAN, -1.25};
    assert_int_equal(sim_emg_max(neg, 3, &m), SIM_EMG_OK);
    assert_close(m, -1.25, 0);
    assert_int_equal(sim_emg_max(nn, 2, &m), SIM_EMG_EEMPTY);
    assert_int_equal(sim_emg_max(a, 0, &m), SIM_EMG_EINVAL);
    double nrm[10];
    assert_int_equal(sim_emg_normalise(a, 10, 2.5, nrm), SIM_EMG_OK);
    assert_close(nrm[7], 3.2, 1e-15);
    assert_int_equal(sim_emg_normalise(a, 10, 0.0, nrm), SIM_EMG_ERANGE);
    assert_int_equal(sim_emg_normalise(a, 10, INFINITY, nrm), SIM_EMG_ERANGE);
    assert_int_equal(sim_emg_normalise(NULL, 10, 1.0, nrm), SIM_EMG_EINVAL);
}

/* The chain equals its steps. */
static void test_chain(void **state)
{
    (void)state;
    enum { N = 1003, SPF = 10, NFR = 100 };
    double *raw = malloc(N * sizeof *raw), *s1 = malloc(N * sizeof *s1);
    double *s2 = malloc(N * sizeof *s2), want[NFR], got[NFR];
    uint64_t sd = 0x5eedULL;
    for (size_t k = 0; k < N; k++) raw[k] = 2048 + fx_uniform(&sd, -600, 600);
    assert_int_equal(sim_emg_volts(raw, N, 2047.5, 0.0003, 2.0, s1), SIM_EMG_OK);
    assert_int_equal(sim_emg_rectify(s1, N, s1), SIM_EMG_OK);
    assert_int_equal(sim_emg_moving_rms(s1, N, SIM_EMG_DEFAULT_WINDOW, s2), SIM_EMG_OK);
    assert_int_equal(sim_emg_resample(s2, N, SPF, NFR, want), SIM_EMG_OK);
    assert_int_equal(sim_emg_envelope(raw, N, 2047.5, 0.0003, 2.0, SIM_EMG_DEFAULT_WINDOW, SPF, NFR, got),
                     SIM_EMG_OK);
    for (size_t f = 0; f < NFR; f++) assert_close(got[f], want[f], 0);
    assert_int_equal(sim_emg_envelope(raw, 20, 0, 1, 1, 30, 2, 10, got), SIM_EMG_EWINDOW);
    assert_int_equal(sim_emg_envelope(raw, N, 0, 1, 1, 30, SPF, NFR + 1, got), SIM_EMG_ESHORT);
    assert_int_equal(sim_emg_envelope(raw, N, 0, 1, 1, 30, 0, NFR, got), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_envelope(NULL, N, 0, 1, 1, 30, SPF, NFR, got), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_envelope(raw, N, NAN, 1, 1, 30, SPF, NFR, got), SIM_EMG_EINVAL);
    free(raw);
    free(s1);
    free(s2);
}

static sim_emg_moment_param biceps_param(void)
{
    sim_emg_moment_param p = {61.3, 8.2, 0.270, 0.45, 2.70, 0.25, 1.8, 0.17};
    return p;
}

static void test_moment(void **state)
{
    (void)state;
    sim_emg_moment_param p = biceps_param();
    /* f_length: 1 at rest, 1/e one sqrt(gamma) away */
    assert_close(sim_emg_f_length(&p, 0.270), 1.0, 1e-15);
    assert_close(sim_emg_f_length(&p, 0.270 * (1 + sqrt(0.45))), exp(-1.0), 1e-15);
    assert_close(sim_emg_f_length(&p, 0.270 * (1 - sqrt(0.45))), exp(-1.0), 1e-15);
    /* f_velocity is MODEL.md 5's alpha: against the dynamics' own implementation */
    dyn_muscle_law law;
    memset(&law, 0, sizeof law);
    law.hill = 1;
    law.vmax = p.vmax;
    law.hill_short = p.c_short;
    law.hill_len_max = p.c_max;
    law.hill_len = p.c_len;
    for (double v = -3.4; v <= 3.4; v += 0.0173)
        assert_close(sim_emg_f_velocity(&p, v), dyn_muscle_alpha(&law, v), 1e-14);
    assert_close(sim_emg_f_velocity(&p, 0.0), 1.0, 0);

    /* Sign: a tension F in the biceps gives the same generalized force as the model's
     * element would with that tension. */
    dyn_model_arm_param ap = fx_arm(83.7, 0.0, 1);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&ap, &md), DYN_MODEL_OK);
    double q[13], qd[13] = {0}, qdd[13] = {0};
    uint64_t s = 0xfeedULL;
    fx_state(&s, 13, q, qd, qdd);
    memset(qd, 0, sizeof qd);
    dyn_lagrange_result r;
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &r), DYN_LAGRANGE_OK);
    const double l = r.length[DYN_MODEL_ARM_BICEPS];
    const double act = 0.437;
    double qm, f;
    assert_int_equal(
        sim_emg_moment(&p, act, l, 0.0, r.moment_arm[DYN_MODEL_ARM_BICEPS][DYN_MODEL_ARM_ELBOW_FLEX], &qm, &f),
        SIM_EMG_OK);
    assert_close(f, act * 61.3 * 8.2 * exp(-pow(l / 0.270 - 1, 2) / 0.45), 1e-12);
    /* the element's law made to pull with exactly f at this length */
    dyn_muscle_law pull;
    memset(&pull, 0, sizeof pull);
    pull.e1 = 0.5 * l;
    pull.k1 = f / (l - pull.e1);
    md.muscle[DYN_MODEL_ARM_BICEPS].law = pull;
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &r), DYN_LAGRANGE_OK);
    assert_close(qm, r.muscle_q[DYN_MODEL_ARM_BICEPS][DYN_MODEL_ARM_ELBOW_FLEX], 1e-12 * fabs(qm));
    assert_true(fabs(qm) > 0);
    /* NULL force allowed; activation NaN propagates */
    assert_int_equal(sim_emg_moment(&p, NAN, l, 0.1, 0.02, &qm, NULL), SIM_EMG_OK);
    assert_true(isnan(qm));

    assert_int_equal(sim_emg_moment(NULL, act, l, 0, 0.02, &qm, NULL), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_moment(&p, act, l, 0, 0.02, NULL, NULL), SIM_EMG_EINVAL);
    assert_int_equal(sim_emg_moment(&p, act, 0.0, 0, 0.02, &qm, NULL), SIM_EMG_ERANGE);
    assert_int_equal(sim_emg_moment(&p, -0.1, l, 0, 0.02, &qm, NULL), SIM_EMG_ERANGE);
    assert_int_equal(sim_emg_moment(&p, act, INFINITY, 0, 0.02, &qm, NULL), SIM_EMG_EINVAL);
    double *fields[] = {&p.gain, &p.pcsa_cm2, &p.rest_length, &p.gamma,
                        &p.vmax, &p.c_short,  &p.c_max,       &p.c_len};
    for (size_t i = 0; i < 8; i++) {
        const double keep = *fields[i];
        *fields[i] = NAN;
        assert_int_equal(sim_emg_moment(&p, act, l, 0, 0.02, &qm, NULL), SIM_EMG_EINVAL);
        *fields[i] = i == 6 ? 0.5 : -1.0;
        assert_int_equal(sim_emg_moment(&p, act, l, 0, 0.02, &qm, NULL), SIM_EMG_ERANGE);
        *fields[i] = keep;
    }
}

static void test_pearson(void **state)
{
    (void)state;
    enum { N = 400 };
    double x[N], y[N];
    uint64_t s = 0xabcULL;
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, n = 0;
    for (size_t i = 0; i < N; i++) {
        x[i] = fx_uniform(&s, -2, 5);
        y[i] = 0.7 * x[i] + fx_uniform(&s, -1.5, 1.5);
        if (i % 37 == 5) x[i] = NAN;
        if (i % 41 == 9) y[i] = NAN;
        if (isnan(x[i]) || isnan(y[i])) continue;
        n++;
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        syy += y[i] * y[i];
        sxy += x[i] * y[i];
    }
    double r;
    size_t np;
    assert_int_equal(sim_emg_pearson(x, y, N, &r, &np), SIM_EMG_OK);
    assert_int_equal(np, (size_t)n);
    assert_close(r, (n * sxy - sx * sy) / sqrt((n * sxx - sx * sx) * (n * syy - sy * sy)), 1e-12);
    assert_int_equal(sim_emg_pearson(x, y, N, &r, NULL), SIM_EMG_OK);
    const double c[3] = {1, 1, 1};
    assert_int_equal(sim_emg_pearson(x, c, 3, &r, NULL), SIM_EMG_EDEGENERATE);
    assert_true(isnan(r));
    assert_int_equal(sim_emg_pearson(x, y, 1, &r, &np), SIM_EMG_EDEGENERATE);
    assert_int_equal(np, 1);
    assert_int_equal(sim_emg_pearson(NULL, y, 3, &r, NULL), SIM_EMG_EINVAL);

    for (int k = 0; k < SIM_EMG_NSTATUS; k++) assert_true(strlen(sim_emg_strerror(k)) > 0);
    assert_string_equal(sim_emg_strerror(SIM_EMG_NSTATUS), "emg: unknown status");
    assert_string_equal(sim_emg_strerror(-3), "emg: unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_envelope_recovery),
        cmocka_unit_test(test_rms_edges),
        cmocka_unit_test(test_volts_resample_normalise),
        cmocka_unit_test(test_chain),
        cmocka_unit_test(test_moment),
        cmocka_unit_test(test_pearson),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
