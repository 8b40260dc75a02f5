/* test_cycle.c - pitch-cycle normalisation (src/kin/cycle.c, MODEL.md 7).
 *
 * Expected values: a signal linear in time maps exactly (a natural spline reproduces a
 * line); a sinusoid matches its analytic values at the 101 percentages within the cubic
 * spline's interpolation error 5/384 h^4 max|f''''| (plus a natural-end term decaying by
 * (2 - sqrt 3) per frame, made negligible by valid data beyond FC and MIR); MER/BR
 * percentages and the registered warp are computed here from their definitions.  The file
 * includes cycle.c to provoke the GSL failure path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "kin_testutil.h"

#include <gsl/gsl_errno.h>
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
    /* GSL refuses a non-increasing abscissa; the module reports rather than aborts. */
    kin_cycle_run run = {NULL, 0, 0, NULL};
    double v;
    run.ip = gsl_interp_alloc(gsl_interp_cspline, 3);
    assert_non_null(run.ip);
    double tt[3] = {0.0, 1.0, 2.0}, yy[3] = {1, 2, 3};
    run.t = tt;
    run.r0 = 0;
    run.r1 = 3;
    assert_int_equal(gsl_interp_init(run.ip, tt, yy, 3), GSL_SUCCESS);
    assert_int_equal(kin_cycle_eval(yy, 3, 0.5, &run, &v), KIN_CYCLE_OK);
    KT_NEAR(v, 1.5, 1e-15);
    /* Claim the cached run reaches frame 3: t = 2.5 passes the bracket check but lies past
     * the interpolator's last knot, and GSL's domain error comes back as a status. */
    double y4[4] = {1, 2, 3, 4};
    run.r1 = 4;
    assert_int_equal(kin_cycle_eval(y4, 4, 2.5, &run, &v), KIN_CYCLE_EGSL);
    kin_cycle_run_clear(&run);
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
        cmocka_unit_test(test_event_pct),
        cmocka_unit_test(test_linear_exact),
        cmocka_unit_test(test_sinusoid),
        cmocka_unit_test(test_register),
        cmocka_unit_test(test_nan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
