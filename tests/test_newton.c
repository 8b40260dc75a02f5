/* test_newton.c - the Newton-Euler twin (src/dyn/newton.c): closed forms of a rotating,
 * sliding body, Lagrange = Newton-Euler on 10,000 random states of the arm, the mass matrix
 * and bias of lagrange.c against it, joint reactions at rest, the two-model pass
 * (dyn_newton_inverse_pair) equal to two single ones to the bit, error paths, and the time
 * per frame of both engines (printed for the lead).  MODEL.md 4. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "dyn/lagrange.h"
#include "dyn/newton.h"
#include "dyn_fixtures.h"

static const double G = 9.81;

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

/* A body turning about lab y by theta and sliding out along its own -z by r, with a point
 * mass at its origin and inertia j about its y axis. */
static void test_sliding_rod(void **state)
{
    (void)state;
    const double m = 1.917, j = 0.0731;
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 2, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.offset[2] = 0.87;
    b.nprim = 2;
    b.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 1, 1.0, 0};
    b.prim[1] = (dyn_model_prim){DYN_MODEL_PRIM_TRANS, 2, -1.0, 1};
    b.mass = m;
    b.inertia[0] = 0.031;
    b.inertia[1] = j;
    b.inertia[2] = 0.012;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    uint64_t s = 0x2468aceULL;
    for (int i = 0; i < 500; i++) {
        const double th = fx_uniform(&s, -3, 3), r = fx_uniform(&s, -1.5, 1.5);
        const double w = fx_uniform(&s, -20, 20), rd = fx_uniform(&s, -5, 5);
        const double a = fx_uniform(&s, -300, 300), rdd = fx_uniform(&s, -100, 100);
        double q[2] = {th, r}, qd[2] = {w, rd}, qdd[2] = {a, rdd};
        const double want_th = (m * r * r + j) * a + 2 * m * r * rd * w + m * G * r * sin(th);
        const double want_r = m * (rdd - r * w * w - G * cos(th));
        dyn_newton_result res;
        assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &res), DYN_NEWTON_OK);
        assert_int_equal(res.ncoord, 2);
        assert_close(res.q[0], want_th, 1e-12 * (fabs(want_th) + 1e3));
        assert_close(res.q[1], want_r, 1e-12 * (fabs(want_r) + 1e3));
        dyn_lagrange_result lr;
        assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &lr), DYN_LAGRANGE_OK);
        assert_close(lr.net[0], want_th, 1e-12 * (fabs(want_th) + 1e3));
        assert_close(lr.net[1], want_r, 1e-12 * (fabs(want_r) + 1e3));
    }
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

enum { NSTATE = 10000 };

/* The check: every rigid-body Q of both engines to 1e-9 relative, on random
 * states, with the ball riding in the hand and the muscles present (which `net` and
 * Newton-Euler both leave out). */
static void test_lagrange_equals_newton(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(88.45, 0.145, 1);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    static double q[NSTATE][13], qd[NSTATE][13], qdd[NSTATE][13];
    static double ql[NSTATE][13], qn[NSTATE][13];
    uint64_t s = 0x9e3779b97f4a7c15ULL;
    for (size_t i = 0; i < NSTATE; i++) {
        fx_state(&s, 13, q[i], qd[i], qdd[i]);
        for (size_t k = 6; k < 13; k++) q[i][k] *= 0.5; /* muscle ends apart */
    }
    double t0 = seconds();
    for (size_t i = 0; i < NSTATE; i++) {
        dyn_lagrange_result lr;
        assert_int_equal(dyn_lagrange_inverse(&md, q[i], qd[i], qdd[i], &lr), DYN_LAGRANGE_OK);
        memcpy(ql[i], lr.net, sizeof ql[i]);
    }
    double t1 = seconds();
    for (size_t i = 0; i < NSTATE; i++) {
        dyn_newton_result nr;
        assert_int_equal(dyn_newton_inverse(&md, q[i], qd[i], qdd[i], &nr), DYN_NEWTON_OK);
        memcpy(qn[i], nr.q, sizeof qn[i]);
    }
    double t2 = seconds();
    /* Relative to |Q| itself, floored at 1e-3 of that coordinate's RMS over the states: a
     * Q that cancels to a thousandth of its usual size (the pronation moment when the
     * hand's tiny long-axis inertia meets large rates) cannot keep 9 digits relative to
     * itself in any double-precision method, and the floor keeps the test about the
     * engines rather than about rounding.  The count of floored cases is printed. */
    double rms[13] = {0};
    for (size_t i = 0; i < NSTATE; i++)
        for (size_t k = 0; k < 13; k++) rms[k] += qn[i][k] * qn[i][k] / NSTATE;
    for (size_t k = 0; k < 13; k++) rms[k] = sqrt(rms[k]);
    double worst = 0;
    int floored = 0;
    for (size_t i = 0; i < NSTATE; i++) {
        for (size_t k = 0; k < 13; k++) {
            const double den = fmax(fabs(qn[i][k]), 1e-3 * rms[k]);
            floored += den > fabs(qn[i][k]);
            const double rel = fabs(ql[i][k] - qn[i][k]) / den;
            if (rel > worst) worst = rel;
            if (!(rel <= 1e-9)) {
                print_error("state %zu coord %zu: lagrange %.17g newton %.17g\n", i, k,
                            ql[i][k], qn[i][k]);
                fail();
            }
        }
    }
    const double us_l = 1e6 * (t1 - t0) / NSTATE, us_n = 1e6 * (t2 - t1) / NSTATE;
    printf("dyn bench: lagrange %.3f us/frame (with 5 muscles), newton-euler %.3f us/frame, "
           "ratio %.2f; worst relative difference %.2e over %d states x 13 (%d floored)\n",
           us_l, us_n, us_l / us_n, worst, NSTATE, floored);
}

/* MODEL.md 4's option of a GHJC following its measured path: the upper arm's joint centre
 * moves in the trunk with its own velocity and acceleration; both engines agree. */
static void test_moving_ghjc(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(81.3, 0.145, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    uint64_t s = 0x6a09e667f3bcc908ULL;
    double worst = 0;
    for (int i = 0; i < 2000; i++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        dyn_model_body *ua = &md.body[DYN_MODEL_ARM_UPPER];
        for (int k = 0; k < 3; k++) {
            ua->offset[k] = p.ghjc[k] + fx_uniform(&s, -0.03, 0.03);
            ua->offset_rate[k] = fx_uniform(&s, -1.5, 1.5);
            ua->offset_accel[k] = fx_uniform(&s, -60, 60);
        }
        dyn_lagrange_result lr;
        dyn_newton_result nr;
        assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &lr), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &nr), DYN_NEWTON_OK);
        double big = 0;
        for (size_t k = 0; k < 13; k++) big = fmax(big, fabs(nr.q[k]));
        for (size_t k = 0; k < 13; k++) {
            const double rel = fabs(lr.net[k] - nr.q[k]) / fmax(fabs(nr.q[k]), 1e-6 * big);
            worst = fmax(worst, rel);
        }
    }
    assert_true(worst <= 1e-9);
    /* The path matters: the same state with the centre held still differs. */
    double q[13] = {0}, qd[13] = {0}, qdd[13] = {0};
    dyn_newton_result moving, still;
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &moving), DYN_NEWTON_OK);
    memset(md.body[DYN_MODEL_ARM_UPPER].offset_accel, 0, sizeof md.body[0].offset_accel);
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &still), DYN_NEWTON_OK);
    assert_true(fabs(moving.q[DYN_MODEL_ARM_GH_ABD] - still.q[DYN_MODEL_ARM_GH_ABD]) > 1e-3);
}

/* lagrange.c's M and h from Newton-Euler: with gravity off, NE(q, 0, e_j) is column j of
 * M; NE(q, qdot, 0) with gravity is h of the rigid model. */
static void test_mass_matrix_and_bias(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(75.9, 0.145, 0);
    dyn_model md, weightless;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    p.gravity[2] = 0;
    assert_int_equal(dyn_model_arm_build(&p, &weightless), DYN_MODEL_OK);
    uint64_t s = 0x13579bdfULL;
    for (int i = 0; i < 100; i++) {
        double q[13], qd[13], qdd[13], mass[169], h[13], zero[13] = {0};
        fx_state(&s, 13, q, qd, qdd);
        assert_int_equal(dyn_lagrange_mass_matrix(&md, q, mass), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_bias(&md, q, qd, h), DYN_LAGRANGE_OK);
        dyn_newton_result nr;
        for (size_t j = 0; j < 13; j++) {
            double unit[13] = {0};
            unit[j] = 1;
            assert_int_equal(dyn_newton_inverse(&weightless, q, zero, unit, &nr), DYN_NEWTON_OK);
            for (size_t k = 0; k < 13; k++)
                assert_close(mass[k * 13 + j], nr.q[k], 1e-13 * (fabs(nr.q[k]) + 1));
        }
        assert_int_equal(dyn_newton_inverse(&md, q, qd, zero, &nr), DYN_NEWTON_OK);
        for (size_t k = 0; k < 13; k++)
            assert_close(h[k], nr.q[k], 1e-11 * (fabs(nr.q[k]) + 1));
    }
}

/* At rest every joint carries the weight below it, straight up, and the moment of that
 * weight about the joint centre. */
static void test_reactions_at_rest(void **state)
{
    (void)state;
    const double bm = 69.8, ball = 0.145;
    dyn_model_arm_param p = fx_arm(bm, ball, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    double q[13] = {0}, zero[13] = {0};
    q[DYN_MODEL_ARM_TRUNK_ROT] = -1.43;
    q[DYN_MODEL_ARM_GH_ABD] = 1.21;
    q[DYN_MODEL_ARM_ELBOW_FLEX] = 1.62;
    dyn_newton_result nr;
    assert_int_equal(dyn_newton_inverse(&md, q, zero, zero, &nr), DYN_NEWTON_OK);
    assert_int_equal(nr.nbody, DYN_MODEL_ARM_NBODY);
    const double below_elbow = (0.0161 + 0.0065) * bm + ball;
    assert_close(nr.force[DYN_MODEL_ARM_FORE][2], below_elbow * G, 1e-12);
    assert_close(nr.force[DYN_MODEL_ARM_FORE][0], 0.0, 1e-12);
    const double total = (0.5070 + 0.0263 + 0.0161 + 0.0065) * bm + ball;
    assert_close(nr.force[DYN_MODEL_ARM_TRUNK][2], total * G, 1e-10);
    assert_close(nr.q[DYN_MODEL_ARM_TRUNK_Z], total * G, 1e-10);
    /* Upper arm hanging, forearm raised: the flexion moment is the weight below the elbow
     * times its lever arms, by hand. */
    const double l5 = p.fore_length, l7 = p.hand_length;
    const double lever = 0.0161 * bm * l5 / 2 + 0.0065 * bm * (l5 + l7 / 2) + ball * (l5 + l7);
    double q2[13] = {0};
    q2[DYN_MODEL_ARM_ELBOW_FLEX] = 0.93;
    assert_int_equal(dyn_newton_inverse(&md, q2, zero, zero, &nr), DYN_NEWTON_OK);
    assert_close(nr.q[DYN_MODEL_ARM_ELBOW_FLEX], G * lever * sin(0.93), 1e-12);
}

/* The arm without and with the ball, the GHJC still and moving: dyn_newton_inverse_pair gives
 * each model's dyn_newton_inverse to the bit, in either order, and the ball changes Q. */
static void test_inverse_pair(void **state)
{
    (void)state;
    dyn_model_arm_param p0 = fx_arm(84.6, 0.0, 1), p1 = fx_arm(84.6, 0.145, 1);
    dyn_model m0, m1;
    assert_int_equal(dyn_model_arm_build(&p0, &m0), DYN_MODEL_OK);
    assert_int_equal(dyn_model_arm_build(&p1, &m1), DYN_MODEL_OK);
    uint64_t s = 0xba11ULL;
    double changed = 0;
    for (int i = 0; i < 100; i++) {
        if (i == 50) { /* the ghjc_path option: the upper arm's origin moves */
            fx_moving_ghjc(&m0);
            fx_moving_ghjc(&m1);
        }
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        dyn_newton_result one[2], pair[2], back[2];
        assert_int_equal(dyn_newton_inverse(&m0, q, qd, qdd, &one[0]), DYN_NEWTON_OK);
        assert_int_equal(dyn_newton_inverse(&m1, q, qd, qdd, &one[1]), DYN_NEWTON_OK);
        assert_int_equal(dyn_newton_inverse_pair(&m0, 0.145, q, qd, qdd, pair), DYN_NEWTON_OK);
        assert_int_equal(dyn_newton_inverse_pair(&m1, 0.0, q, qd, qdd, back), DYN_NEWTON_OK);
        assert_memory_equal(&pair[0], &one[0], sizeof one[0]);
        assert_memory_equal(&pair[1], &one[1], sizeof one[1]);
        assert_memory_equal(&back[0], &one[1], sizeof one[1]);
        assert_memory_equal(&back[1], &one[0], sizeof one[0]);
        for (size_t k = 0; k < 13; k++) changed = fmax(changed, fabs(one[1].q[k] - one[0].q[k]));
    }
    assert_true(changed > 0.1); /* N m */
    double q[13] = {0}, qd[13] = {0}, qdd[13] = {0};
    dyn_newton_result out[2];
    assert_int_equal(dyn_newton_inverse_pair(&m0, -0.1, q, qd, qdd, out), DYN_NEWTON_EINVAL);
    assert_int_equal(dyn_newton_inverse_pair(&m0, INFINITY, q, qd, qdd, out), DYN_NEWTON_EINVAL);
    assert_int_equal(dyn_newton_inverse_pair(&m0, 0.1, q, qd, qdd, NULL), DYN_NEWTON_EINVAL);
}

static void test_errors(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(80.2, 0.0, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    double q[13] = {0}, qd[13] = {0}, qdd[13] = {0};
    dyn_newton_result r;
    assert_int_equal(dyn_newton_inverse(NULL, q, qd, qdd, &r), DYN_NEWTON_EINVAL);
    assert_int_equal(dyn_newton_inverse(&md, NULL, qd, qdd, &r), DYN_NEWTON_EINVAL);
    assert_int_equal(dyn_newton_inverse(&md, q, NULL, qdd, &r), DYN_NEWTON_EINVAL);
    assert_int_equal(dyn_newton_inverse(&md, q, qd, NULL, &r), DYN_NEWTON_EINVAL);
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, NULL), DYN_NEWTON_EINVAL);
    q[7] = NAN;
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &r), DYN_NEWTON_EINVAL);
    q[7] = 0;
    qd[2] = INFINITY;
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &r), DYN_NEWTON_EINVAL);
    qd[2] = 0;
    qdd[0] = NAN;
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &r), DYN_NEWTON_EINVAL);
    qdd[0] = 0;
    md.body[DYN_MODEL_ARM_HAND].parent = DYN_MODEL_ARM_BALL; /* a parent after its child */
    assert_int_equal(dyn_newton_inverse(&md, q, qd, qdd, &r), DYN_NEWTON_EMODEL);
    for (int c = 0; c < DYN_NEWTON_NSTATUS; c++)
        assert_true(strlen(dyn_newton_strerror(c)) > 0);
    assert_string_equal(dyn_newton_strerror(DYN_NEWTON_NSTATUS), "newton: unknown status");
    assert_string_equal(dyn_newton_strerror(-3), "newton: unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sliding_rod),
        cmocka_unit_test(test_lagrange_equals_newton),
        cmocka_unit_test(test_moving_ghjc),
        cmocka_unit_test(test_mass_matrix_and_bias),
        cmocka_unit_test(test_reactions_at_rest),
        cmocka_unit_test(test_inverse_pair),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
