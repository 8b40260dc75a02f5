/* test_cycle.c - pitch-cycle normalisation (src/kin/cycle.c, MODEL.md 7).
 *
 * Expected values: a signal linear in time maps exactly (a natural spline reproduces a
 * line); a sinusoid matches its analytic values at the 101 percentages within the cubic
 * spline's interpolation error 5/384 h^4 max|f''''| (plus a natural-end term decaying by
 * (2 - sqrt 3) per frame, made negligible by valid data beyond FC and MIR); MER/BR
 * percentages and the registered warp are computed here from their definitions; the spline
 * is compared bit for bit with GSL's gsl_interp_cspline.  The file includes cycle.c to reach
 * its evaluator and workspace. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "kin_testutil.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/cycle.c"

#define NF 220

static void test_strerror(void **state)
{
    (void)state;
    const char *unknown = kin_cycle_strerror(KIN_CYCLE_ECOUNT);
    assert_string_equal(unknown, kin_cycle_strerror(-1));
    for (int c = 0; c < KIN_CYCLE_ECOUNT; c++) {
        assert_true(strcmp(kin_cycle_strerror(c), unknown) != 0);
        for (int d = 0; d < c; d++)
            assert_true(strcmp(kin_cycle_strerror(c), kin_cycle_strerror(d)) != 0);
    }
}

static void test_errors(void **state)
{
    (void)state;
    double x[NF] = {0}, out[101];
    kin_cycle_events ev = {40, 100, 115, 140}, bad;
    double pm;
    assert_int_equal(kin_cycle_event_pct(NULL, &pm, NULL), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_normalise(NULL, NF, &ev, out, 101), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_normalise(x, 0, &ev, out, 101), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_normalise(x, NF, NULL, out, 101), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, NULL, 101), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, out, 1), KIN_CYCLE_EINVAL);
    const kin_cycle_events bads[] = {
        {100, 40, 115, 140}, {40, 120, 115, 140}, {40, 100, 150, 140}, {40, 40, 40, 40},
    };
    for (size_t k = 0; k < 4; k++) {
        assert_int_equal(kin_cycle_normalise(x, NF, &bads[k], out, 101), KIN_CYCLE_EORDER);
        assert_int_equal(kin_cycle_event_pct(&bads[k], &pm, NULL), KIN_CYCLE_EORDER);
    }
    bad = ev;
    bad.mir = NF;
    assert_int_equal(kin_cycle_normalise(x, NF, &bad, out, 101), KIN_CYCLE_EORDER);
    assert_int_equal(kin_cycle_register(x, NF, &bad, 40, 60, out, 101), KIN_CYCLE_EORDER);
    const double pcts[][2] = {{0, 60}, {60, 60}, {70, 60}, {40, 100}, {NAN, 60}, {40, INFINITY}};
    for (size_t k = 0; k < 6; k++)
        assert_int_equal(kin_cycle_register(x, NF, &ev, pcts[k][0], pcts[k][1], out, 101),
                         KIN_CYCLE_EPCT);
    kin_cycle_ws *ws = kin_cycle_ws_alloc();
    assert_non_null(ws);
    assert_int_equal(kin_cycle_normalise_ws(NULL, x, NF, &ev, out, 101), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_register_ws(NULL, x, NF, &ev, 40, 60, out, 101), KIN_CYCLE_EINVAL);
    assert_int_equal(kin_cycle_normalise_ws(ws, x, NF, &bad, out, 101), KIN_CYCLE_EORDER);
    kin_cycle_ws_free(ws);
    kin_cycle_ws_free(NULL);
}

/* The spline is GSL's natural cubic spline bit for bit: random signals with NaN gaps (runs of
 * every length 1 .. 400), each point evaluated here by gsl_interp_cspline over the point's run
 * (abscissae the frame numbers, as the module used GSL before) and by the module through one
 * workspace kept across all the signals, longer and shorter ones mixed, so its cached
 * factorisation serves runs of other lengths; and the public functions with and without a
 * workspace give the same bits. */
static void test_gsl_identity(void **state)
{
    (void)state;
    uint64_t seed = 0x9e3779b97f4a7c15ull;
    kin_cycle_ws *ws = kin_cycle_ws_alloc();
    assert_non_null(ws);
    const size_t lens[] = {3, 400, 4, 17, 250, 5, 399, 1, 2, 64, 128, 300, 7, 400, 33};
    size_t checked = 0;
    for (size_t L = 0; L < sizeof lens / sizeof lens[0]; L++)
        for (size_t rep = 0; rep < 3; rep++) {
            const size_t run = lens[L] + rep, n = run + 12;
            double *x = malloc(n * sizeof *x), *tt = malloc(n * sizeof *tt);
            assert_non_null(x);
            assert_non_null(tt);
            for (size_t i = 0; i < n; i++) {
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                x[i] = ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 37.0;
            }
            /* NaN at 5 and at 6 + run: one run of `run` samples 6 .. 5 + run, short ones around it. */
            x[5] = NAN;
            x[6 + run] = NAN;
            for (size_t i = 0; i < n; i++)
                tt[i] = (double)i;
            for (double t = 0.0; t <= (double)(n - 1); t += 0.37) {
                size_t i0 = (size_t)floor(t);
                double want;
                if (!isfinite(x[i0]) || (i0 + 1 < n && (double)i0 != t && !isfinite(x[i0 + 1]))) {
                    want = NAN;
                } else if ((double)i0 == t) {
                    want = x[i0];
                } else {
                    size_t r0 = i0, r1 = i0 + 2;
                    while (r0 > 0 && isfinite(x[r0 - 1]))
                        r0--;
                    while (r1 < n && isfinite(x[r1]))
                        r1++;
                    if (r1 - r0 < 3) {
                        want = NAN;
                    } else {
                        gsl_interp *ip = gsl_interp_alloc(gsl_interp_cspline, r1 - r0);
                        assert_non_null(ip);
                        assert_int_equal(gsl_interp_init(ip, tt + r0, x + r0, r1 - r0), GSL_SUCCESS);
                        assert_int_equal(gsl_interp_eval_e(ip, tt + r0, x + r0, t, NULL, &want), GSL_SUCCESS);
                        gsl_interp_free(ip);
                    }
                }
                double got;
                assert_int_equal(kin_cycle_eval(x, n, t, ws, &got), KIN_CYCLE_OK);
                if (isnan(want))
                    assert_true(isnan(got));
                else
                    assert_memory_equal(&got, &want, sizeof got);
                checked++;
            }
            ws->x = NULL; /* the next signal is a new one */
            ws->r1 = 0;
            free(x);
            free(tt);
        }
    assert_true(checked > 5000);
    /* The public functions: with and without a workspace, the same bits. */
    double x[NF], a[101], b[101];
    for (size_t i = 0; i < NF; i++)
        x[i] = sin(0.05 * (double)i) + (i == 70 ? NAN : 0.0);
    kin_cycle_events ev = {40, 100, 115, 140};
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, a, 101), KIN_CYCLE_OK);
    assert_int_equal(kin_cycle_normalise_ws(ws, x, NF, &ev, b, 101), KIN_CYCLE_OK);
    assert_memory_equal(a, b, sizeof a);
    assert_int_equal(kin_cycle_register(x, NF, &ev, 40, 60, a, 101), KIN_CYCLE_OK);
    assert_int_equal(kin_cycle_register_ws(ws, x, NF, &ev, 40, 60, b, 101), KIN_CYCLE_OK);
    assert_memory_equal(a, b, sizeof a);
    kin_cycle_ws_free(ws);
}

static void test_event_pct(void **state)
{
    (void)state;
    kin_cycle_events ev = {40, 100, 115, 140};
    double pm, pb;
    assert_int_equal(kin_cycle_event_pct(&ev, &pm, &pb), KIN_CYCLE_OK);
    KT_NEAR(pm, 60.0, 1e-13);
    KT_NEAR(pb, 75.0, 1e-13);
    kin_cycle_events e2 = {17, 51, 85, 117}; /* release at 68 %, as the dissertation's subject */
    assert_int_equal(kin_cycle_event_pct(&e2, NULL, &pb), KIN_CYCLE_OK);
    KT_NEAR(pb, 68.0, 1e-13);
    assert_int_equal(kin_cycle_event_pct(&e2, &pm, NULL), KIN_CYCLE_OK);
    KT_NEAR(pm, 34.0, 1e-13);
}

/* Linear in time: exact.  The first and last points are the FC and MIR samples. */
static void test_linear_exact(void **state)
{
    (void)state;
    double x[NF], out[101];
    for (size_t i = 0; i < NF; i++)
        x[i] = 2.385 - 0.0417 * (double)i;
    kin_cycle_events ev = {37, 90, 104, 171};
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, out, 101), KIN_CYCLE_OK);
    for (size_t j = 0; j < 101; j++) {
        double t = 37.0 + (double)j / 100.0 * (171.0 - 37.0);
        KT_NEAR(out[j], 2.385 - 0.0417 * t, 1e-12);
    }
    assert_true(out[0] == x[37] && out[100] == x[171]);
}

/* A sinusoid: the analytic values within the spline's interpolation error. */
static void test_sinusoid(void **state)
{
    (void)state;
    const double A = 1.37, om = 2.0 * M_PI * 3.1 / 200.0, ph = 0.25; /* om per frame */
    double x[NF], out[101];
    for (size_t i = 0; i < NF; i++)
        x[i] = A * sin(om * (double)i + ph);
    kin_cycle_events ev = {37, 90, 104, 171}; /* 37 frames of valid data before FC, 48 after */
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, out, 101), KIN_CYCLE_OK);
    double bound = 5.0 / 384.0 * A * pow(om, 4) + A * om * om * pow(2.0 - sqrt(3.0), 30);
    double worst = 0.0;
    for (size_t j = 0; j < 101; j++) {
        double t = 37.0 + (double)j / 100.0 * 134.0;
        double e = fabs(out[j] - A * sin(om * t + ph));
        if (e > worst)
            worst = e;
        assert_true(e <= bound);
    }
    assert_true(worst > 0.0); /* the points between frames are truly interpolated */
    /* 201 points: the same rule, a finer grid. */
    double fine[201];
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, fine, 201), KIN_CYCLE_OK);
    for (size_t j = 0; j < 201; j++)
        assert_true(fabs(fine[j] - A * sin(om * (37.0 + (double)j / 200.0 * 134.0) + ph)) <= bound);
}

/* The registered variant: the warp maps the landmarks to the given percentages; a linear
 * signal follows the piecewise-linear warp exactly. */
static void test_register(void **state)
{
    (void)state;
    double x[NF], out[101];
    for (size_t i = 0; i < NF; i++)
        x[i] = -0.73 + 0.0291 * (double)i;
    kin_cycle_events ev = {37, 90, 104, 171};
    const double pm = 50.0, pb = 70.0;
    assert_int_equal(kin_cycle_register(x, NF, &ev, pm, pb, out, 101), KIN_CYCLE_OK);
    assert_true(out[0] == x[37]);
    assert_true(out[50] == x[90]);
    assert_true(out[70] == x[104]);
    assert_true(out[100] == x[171]);
    for (size_t j = 0; j < 101; j++) {
        double p = (double)j, t;
        if (p <= pm)
            t = 37.0 + p / pm * (90.0 - 37.0);
        else if (p <= pb)
            t = 90.0 + (p - pm) / (pb - pm) * (104.0 - 90.0);
        else
            t = 104.0 + (p - pb) / (100.0 - pb) * (171.0 - 104.0);
        KT_NEAR(out[j], -0.73 + 0.0291 * t, 1e-12);
    }
    /* MER == BR is allowed: the segment between them is one frame. */
    kin_cycle_events e2 = {37, 100, 100, 171};
    assert_int_equal(kin_cycle_register(x, NF, &e2, 40.0, 60.0, out, 101), KIN_CYCLE_OK);
    for (size_t j = 40; j <= 60; j++)
        KT_NEAR(out[j], x[100], 1e-12);
}

/* NaN-aware: exactly the points whose bracketing frames include an invalid one are NaN; a
 * run of 2 samples is too short; whole-frame points need only their frame. */
static void test_nan(void **state)
{
    (void)state;
    double x[NF], out[101];
    for (size_t i = 0; i < NF; i++)
        x[i] = cos(0.05 * (double)i);
    x[80] = NAN;
    x[120] = NAN;
    x[123] = NAN; /* 121-122: a run of 2 */
    kin_cycle_events ev = {40, 90, 110, 140};
    /* span 100 frames, 101 points: t_j = 40 + j, every point a whole frame */
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, out, 101), KIN_CYCLE_OK);
    for (size_t j = 0; j < 101; j++) {
        size_t f = 40 + j;
        if (f == 80 || f == 120 || f == 123)
            assert_true(isnan(out[j]));
        else
            assert_true(out[j] == x[f]);
    }
    /* 201 points: half frames in between. */
    double fine[201];
    assert_int_equal(kin_cycle_normalise(x, NF, &ev, fine, 201), KIN_CYCLE_OK);
    for (size_t j = 0; j < 201; j++) {
        double t = 40.0 + (double)j / 2.0;
        size_t i0 = (size_t)floor(t);
        int whole = (double)i0 == t;
        int bad = !isfinite(x[i0]) || (!whole && !isfinite(x[i0 + 1]));
        int shortrun = !whole && i0 >= 121 && i0 + 1 <= 122;
        if (bad || shortrun) {
            if (!isnan(fine[j]))
                fail_msg("point %zu (t = %g) should be NaN", j, t);
        } else {
            if (!isfinite(fine[j]))
                fail_msg("point %zu (t = %g) should be finite", j, t);
            /* Near a run end the natural condition s'' = 0 leaves O(h^2) accuracy: allowed
             * twice the chord error h^2 max|f''| / 8, with h = 1 frame, f'' <= 0.05^2. */
            KT_NEAR(fine[j], cos(0.05 * t), 2.0 * 0.05 * 0.05 / 8.0);
        }
    }
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_gsl_identity),
        cmocka_unit_test(test_event_pct),
        cmocka_unit_test(test_linear_exact),
        cmocka_unit_test(test_sinusoid),
        cmocka_unit_test(test_register),
        cmocka_unit_test(test_nan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
