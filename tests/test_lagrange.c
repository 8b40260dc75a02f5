/* test_lagrange.c - the Lagrangian engine (src/dyn/lagrange.c) against textbook equations
 * of motion, the dissertation's spring pendulum (Eq. 38-39), exact mass scaling, the static
 * arm by hand, the muscles-only pass (dyn_lagrange_muscles) equal to the full one to the
 * bit, the two-model pass (dyn_lagrange_inverse_pair) equal to two single ones to the bit, and
 * its own error paths.  MODEL.md 4-5. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "dyn/lagrange.h"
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

static dyn_model_prim rot(int axis, double sign, size_t coord)
{
    dyn_model_prim p = {DYN_MODEL_PRIM_ROT, axis, sign, coord};
    return p;
}

/* A uniform cylinder hinged at one end (offset from the lab origin), swinging about
 * axis `axis` with sign `sign`. */
static dyn_model cylinder_pendulum(int axis, double sign, double m, double l, double r)
{
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 1, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.offset[0] = 0.31;
    b.offset[1] = -0.27;
    b.offset[2] = 1.43;
    b.nprim = 1;
    b.prim[0] = rot(axis, sign, 0);
    b.mass = m;
    b.com[2] = -0.5 * l;
    dyn_model_cylinder_inertia(m, r, l, b.inertia);
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    return md;
}

static void test_simple_pendulum(void **state)
{
    (void)state;
    const double m = 2.385, l = 0.731, r = 0.0413;
    /* Parallel axis: I about the hinge = m (3 r^2 + l^2) / 12 + m (l/2)^2. */
    const double ipivot = m * (3 * r * r + l * l) / 12.0 + m * 0.25 * l * l;
    uint64_t s = 0x1234567ULL;
    for (int axis = 0; axis < 2; axis++) {
        dyn_model md = cylinder_pendulum(axis, axis ? 1.0 : -1.0, m, l, r);
        for (int i = 0; i < 200; i++) {
            double q = fx_uniform(&s, -3, 3), qd = fx_uniform(&s, -20, 20);
            double qdd = fx_uniform(&s, -300, 300);
            dyn_lagrange_result res;
            assert_int_equal(dyn_lagrange_inverse(&md, &q, &qd, &qdd, &res), DYN_LAGRANGE_OK);
            const double want = ipivot * qdd + m * G * 0.5 * l * sin(q);
            assert_close(res.net[0], want, 1e-12 * (fabs(want) + ipivot * 300));
            assert_close(res.drive[0], res.net[0], 0.0);
            assert_close(res.kinetic, 0.5 * ipivot * qd * qd, 1e-12 * ipivot * 400);
            assert_close(res.gravity_energy, m * G * (1.43 - 0.5 * l * cos(q)), 1e-12 * m * G);
        }
    }
}

/* A point pendulum whose pivot follows a prescribed path (a moving joint centre): with
 * pivot acceleration (ax, ay, az) the textbook equation about y is
 * m l^2 th'' + m l ((g + az) sin th - ax cos th) = Q; ay acts along the hinge axis. */
static void test_moving_pivot(void **state)
{
    (void)state;
    const double m = 1.418, l = 0.683;
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 1, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.nprim = 1;
    b.prim[0] = rot(1, 1.0, 0);
    b.mass = m;
    b.com[2] = -l;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    /* An element from a ground point to the bob: dyn_lagrange_muscles (the poses alone) must
     * give dyn_lagrange_inverse's length, velocity and tension to the bit, the moving
     * pivot's offset rate included. */
    dyn_model_muscle mu;
    memset(&mu, 0, sizeof mu);
    mu.origin_body = DYN_MODEL_GROUND;
    mu.origin[0] = 0.31;
    mu.origin[2] = 0.9;
    mu.insertion_body = 0;
    mu.insertion[2] = -l;
    mu.law = fx_law(10.0, 1.2);
    assert_int_equal(dyn_model_add_muscle(&md, &mu, NULL), DYN_MODEL_OK);
    uint64_t s = 0x0badcafeULL;
    for (int i = 0; i < 300; i++) {
        for (int k = 0; k < 3; k++) {
            md.body[0].offset[k] = fx_uniform(&s, -1, 1);
            md.body[0].offset_rate[k] = fx_uniform(&s, -3, 3);
            md.body[0].offset_accel[k] = fx_uniform(&s, -30, 30);
        }
        double q = fx_uniform(&s, -3, 3), qd = fx_uniform(&s, -15, 15);
        double qdd = fx_uniform(&s, -200, 200);
        dyn_lagrange_result r;
        assert_int_equal(dyn_lagrange_inverse(&md, &q, &qd, &qdd, &r), DYN_LAGRANGE_OK);
        const double *acc = md.body[0].offset_accel;
        const double want = m * l * l * qdd + m * l * ((G + acc[2]) * sin(q) - acc[0] * cos(q));
        assert_close(r.net[0], want, 1e-12 * (fabs(want) + m * l * l * 200));
        double len, vel, force;
        assert_int_equal(dyn_lagrange_muscles(&md, &q, &qd, &len, &vel, &force), DYN_LAGRANGE_OK);
        assert_true(len == r.length[0] && vel == r.velocity[0] && force == r.force[0]);
    }
}

/* Two point masses on massless rods, the second hinged to the first (relative angle). */
static void test_double_pendulum(void **state)
{
    (void)state;
    const double m1 = 1.734, m2 = 0.829, l1 = 0.612, l2 = 0.457;
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 2, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.nprim = 1;
    b.prim[0] = rot(1, 1.0, 0);
    b.mass = m1;
    b.com[2] = -l1;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    memset(&b, 0, sizeof b);
    b.parent = 0;
    b.offset[2] = -l1;
    b.nprim = 1;
    b.prim[0] = rot(1, 1.0, 1);
    b.mass = m2;
    b.com[2] = -l2;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);

    uint64_t s = 0xfeedbeefULL;
    for (int i = 0; i < 500; i++) {
        double q[2], qd[2], qdd[2];
        fx_state(&s, 2, q, qd, qdd);
        /* Textbook equations in absolute angles p1 = q1, p2 = q1 + q2 ... */
        const double p1 = q[0], p2 = q[0] + q[1], w1 = qd[0], w2 = qd[0] + qd[1];
        const double a1 = qdd[0], a2 = qdd[0] + qdd[1], d = p1 - p2;
        const double e1 = (m1 + m2) * l1 * l1 * a1 + m2 * l1 * l2 * a2 * cos(d) +
                          m2 * l1 * l2 * w2 * w2 * sin(d) + (m1 + m2) * G * l1 * sin(p1);
        const double e2 = m2 * l2 * l2 * a2 + m2 * l1 * l2 * a1 * cos(d) -
                          m2 * l1 * l2 * w1 * w1 * sin(d) + m2 * G * l2 * sin(p2);
        /* ... and by virtual work Q_rel1 = E1 + E2, Q_rel2 = E2. */
        dyn_lagrange_result res;
        assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &res), DYN_LAGRANGE_OK);
        const double tol = 1e-12 * (fabs(e1) + fabs(e2) + 1e3);
        assert_close(res.net[0], e1 + e2, tol);
        assert_close(res.net[1], e2, tol);
    }
}

/* The dissertation's spring pendulum: a point mass on a spring-dashpot of rest length L
 * hung from a pivot.  q = (theta, r); theta from the downward vertical. */
static dyn_model spring_pendulum(double m, double k, double rest, double c)
{
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 2, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.nprim = 2;
    b.prim[0] = rot(1, 1.0, 0);
    b.prim[1].kind = DYN_MODEL_PRIM_TRANS;
    b.prim[1].axis = 2;
    b.prim[1].sign = -1.0;
    b.prim[1].coord = 1;
    b.mass = m;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    dyn_model_muscle mu;
    memset(&mu, 0, sizeof mu);
    mu.origin_body = DYN_MODEL_GROUND;
    mu.insertion_body = 0;
    mu.law.k1 = k;
    mu.law.e1 = rest;
    mu.law.mu = c;
    assert_int_equal(dyn_model_add_muscle(&md, &mu, NULL), DYN_MODEL_OK);
    return md;
}

static void eq38_39(double m, double k, double rest, double c, const double *q,
                    const double *qd, double *qdd)
{
    const double th = q[0], r = q[1], thd = qd[0], rd = qd[1];
    qdd[1] = r * thd * thd + G * cos(th) - (k / m) * (r - rest) - (c / m) * rd;
    qdd[0] = -(2 * rd * thd + G * sin(th)) / r;
}

static void test_spring_pendulum(void **state)
{
    (void)state;
    const double m = 1.275, k = 183.4, rest = 0.648, c = 2.17;
    dyn_model md = spring_pendulum(m, k, rest, c);
    uint64_t s = 0xabcdef12ULL;
    for (int i = 0; i < 500; i++) {
        double q[2] = {fx_uniform(&s, -2.5, 2.5), fx_uniform(&s, 0.2, 1.4)};
        double qd[2] = {fx_uniform(&s, -9, 9), fx_uniform(&s, -4, 4)};
        double qdd[2];
        eq38_39(m, k, rest, c, q, qd, qdd);
        dyn_lagrange_result res;
        assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &res), DYN_LAGRANGE_OK);
        /* Free motion: the joints supply nothing once the spring-dashpot is included. */
        const double scale = m * (G + 100.0) * 2.0 + k;
        assert_close(res.drive[0], 0.0, 1e-12 * scale);
        assert_close(res.drive[1], 0.0, 1e-12 * scale);
        assert_close(res.length[0], q[1], 1e-15);
        assert_close(res.velocity[0], qd[1], 1e-14);
        assert_close(res.moment_arm[0][0], 0.0, 1e-15);
        assert_close(res.moment_arm[0][1], 1.0, 1e-15);
        assert_close(res.force[0], k * (q[1] - rest) + c * qd[1], 1e-12 * k);
        assert_close(res.spring_energy, 0.5 * k * (q[1] - rest) * (q[1] - rest), 1e-12 * k);

        /* The forward-dynamics terms: M qddot = -h must give the same accelerations. */
        double mass[4], h[2];
        assert_int_equal(dyn_lagrange_mass_matrix(&md, q, mass), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_bias(&md, q, qd, h), DYN_LAGRANGE_OK);
        assert_close(mass[0], m * q[1] * q[1], 1e-14);
        assert_close(mass[1], 0.0, 1e-14);
        assert_close(mass[2], 0.0, 1e-14);
        assert_close(mass[3], m, 1e-14);
        assert_close(-h[0] / mass[0], qdd[0], 1e-10 * (fabs(qdd[0]) + 1));
        assert_close(-h[1] / mass[3], qdd[1], 1e-10 * (fabs(qdd[1]) + 1));
        double x[2] = {0.713, -1.29}, mx[2];
        assert_int_equal(dyn_lagrange_mass_times(&md, q, x, mx), DYN_LAGRANGE_OK);
        assert_close(mx[0], mass[0] * x[0], 1e-14);
        assert_close(mx[1], mass[3] * x[1], 1e-14);
        double T, V;
        assert_int_equal(dyn_lagrange_energy(&md, q, qd, &T, &V), DYN_LAGRANGE_OK);
        assert_close(T, 0.5 * m * (qd[1] * qd[1] + q[1] * q[1] * qd[0] * qd[0]), 1e-12 * m * 100);
        assert_close(V, -m * G * q[1] * cos(q[0]) + 0.5 * k * (q[1] - rest) * (q[1] - rest),
                     1e-12 * k);
    }
}

/* Q is linear in the masses when every segment's mass is a fraction of the body's. */
static void test_mass_scaling(void **state)
{
    (void)state;
    dyn_model_arm_param p1 = fx_arm(78.43, 0.0, 0), p2 = fx_arm(78.43 * 1.3719, 0.0, 0);
    dyn_model m1, m2;
    assert_int_equal(dyn_model_arm_build(&p1, &m1), DYN_MODEL_OK);
    assert_int_equal(dyn_model_arm_build(&p2, &m2), DYN_MODEL_OK);
    uint64_t s = 0x5151ULL;
    for (int i = 0; i < 300; i++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        dyn_lagrange_result r1, r2;
        assert_int_equal(dyn_lagrange_inverse(&m1, q, qd, qdd, &r1), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse(&m2, q, qd, qdd, &r2), DYN_LAGRANGE_OK);
        double big = 0;
        for (size_t k = 0; k < 13; k++) big = fmax(big, fabs(r1.net[k]));
        for (size_t k = 0; k < 13; k++)
            assert_close(r2.net[k], 1.3719 * r1.net[k], 1e-13 * 1.3719 * big);
    }
}

/* Arm abducted 90 deg (pointing lateral, -Y), straight, trunk upright, everything still:
 * the abduction moment holds the weight of every distal body at its lever arm. */
static void test_static_arm(void **state)
{
    (void)state;
    const double bm = 91.7, ball = 0.145;
    dyn_model_arm_param p = fx_arm(bm, ball, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    double q[13] = {0}, qd[13] = {0}, qdd[13] = {0};
    q[DYN_MODEL_ARM_TRUNK_X] = 0.41;
    q[DYN_MODEL_ARM_TRUNK_Y] = -1.2;
    q[DYN_MODEL_ARM_TRUNK_Z] = 1.07;
    q[DYN_MODEL_ARM_GH_ABD] = M_PI / 2;
    dyn_lagrange_result res;
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &res), DYN_LAGRANGE_OK);
    const double l4 = p.upper_length, l5 = p.fore_length, l7 = p.hand_length;
    const double mu = 0.0263 * bm, mf = 0.0161 * bm, mh = 0.0065 * bm;
    const double want = G * (mu * l4 / 2 + mf * (l4 + l5 / 2) + mh * (l4 + l5 + l7 / 2) +
                             ball * (l4 + l5 + l7));
    assert_close(res.net[DYN_MODEL_ARM_GH_ABD], want, 1e-12 * want);
    /* The elbow and horizontal-abduction axes are vertical and the long axis holds every
     * centre of mass: no gravity moment about them. */
    assert_close(res.net[DYN_MODEL_ARM_GH_HABD], 0.0, 1e-12 * want);
    assert_close(res.net[DYN_MODEL_ARM_GH_AXIAL], 0.0, 1e-12 * want);
    assert_close(res.net[DYN_MODEL_ARM_ELBOW_FLEX], 0.0, 1e-12 * want);
    const double total = (0.5070 + 0.0263 + 0.0161 + 0.0065) * bm + ball;
    assert_close(res.net[DYN_MODEL_ARM_TRUNK_Z], total * G, 1e-12 * total * G);
    assert_close(res.net[DYN_MODEL_ARM_TRUNK_X], 0.0, 1e-12 * total * G);
    assert_close(res.net[DYN_MODEL_ARM_TRUNK_Y], 0.0, 1e-12 * total * G);
}

/* With the five elements: their bookkeeping, and M qddot + h = drive. */
static void test_arm_muscles(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(84.6, 0.145, 1);
    dyn_model md, rigid;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    p.with_muscles = 0;
    assert_int_equal(dyn_model_arm_build(&p, &rigid), DYN_MODEL_OK);
    assert_int_equal(md.nmuscle, 5);
    uint64_t s = 0x777ULL;
    for (int i = 0; i < 200; i++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        for (size_t k = 6; k < 13; k++) q[k] *= 0.5; /* keep the muscle ends apart */
        dyn_lagrange_result res, rr;
        assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &res), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse(&rigid, q, qd, qdd, &rr), DYN_LAGRANGE_OK);
        assert_int_equal(res.nmuscle, 5);
        double len[5], vel[5], force[5];
        assert_int_equal(dyn_lagrange_muscles(&md, q, qd, len, vel, force), DYN_LAGRANGE_OK);
        for (size_t j = 0; j < 5; j++)
            assert_true(len[j] == res.length[j] && vel[j] == res.velocity[j] && force[j] == res.force[j]);
        double big = 0;
        for (size_t k = 0; k < 13; k++) {
            assert_close(res.net[k], rr.net[k], 0.0); /* net excludes the muscles */
            big = fmax(big, fabs(res.drive[k]));
        }
        for (size_t j = 0; j < 5; j++) {
            unsigned char spans[DYN_MODEL_MAX_COORDS];
            assert_int_equal(dyn_model_muscle_spans(&md, j, spans), DYN_MODEL_OK);
            double ldot = 0;
            for (size_t k = 0; k < 13; k++) {
                ldot += res.moment_arm[j][k] * qd[k];
                if (!spans[k]) assert_close(res.moment_arm[j][k], 0.0, 0.0);
                assert_close(res.muscle_q[j][k], -res.force[j] * res.moment_arm[j][k], 1e-9);
            }
            assert_close(res.velocity[j], ldot, 1e-12 * 40);
            assert_close(res.force[j],
                         dyn_muscle_tension(&md.muscle[j].law, res.length[j], ldot, NULL, NULL),
                         1e-9 * fabs(res.force[j]) + 1e-9);
        }
        for (size_t k = 0; k < 13; k++) {
            double sum = 0;
            for (size_t j = 0; j < 5; j++) sum += res.muscle_q[j][k];
            assert_close(res.drive[k], res.net[k] - sum, 1e-12 * big);
        }
        double mass[169], h[13];
        assert_int_equal(dyn_lagrange_mass_matrix(&md, q, mass), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_bias(&md, q, qd, h), DYN_LAGRANGE_OK);
        for (size_t k = 0; k < 13; k++) {
            double mq = 0;
            for (size_t j = 0; j < 13; j++) {
                mq += mass[k * 13 + j] * qdd[j];
                assert_close(mass[k * 13 + j], mass[j * 13 + k], 0.0);
            }
            assert_close(mq + h[k], res.drive[k], 1e-10 * big);
        }
    }
    /* The biceps and triceps span only the elbow; the shoulder elements the three GH
     * angles. */
    unsigned char spans[DYN_MODEL_MAX_COORDS];
    assert_int_equal(dyn_model_muscle_spans(&md, DYN_MODEL_ARM_BICEPS, spans), DYN_MODEL_OK);
    for (size_t k = 0; k < 13; k++) assert_int_equal(spans[k], k == DYN_MODEL_ARM_ELBOW_FLEX);
    assert_int_equal(dyn_model_muscle_spans(&md, DYN_MODEL_ARM_INFRASPINATUS, spans), DYN_MODEL_OK);
    for (size_t k = 0; k < 13; k++)
        assert_int_equal(spans[k], k >= DYN_MODEL_ARM_GH_ABD && k <= DYN_MODEL_ARM_GH_AXIAL);
}

/* The arm without and with the ball (and with a moving GHJC): dyn_lagrange_inverse_pair gives
 * each model's dyn_lagrange_inverse to the bit, in either order, and the ball changes Q. */
static void test_inverse_pair(void **state)
{
    (void)state;
    dyn_model_arm_param p0 = fx_arm(84.6, 0.0, 1), p1 = fx_arm(84.6, 0.145, 1);
    dyn_model m0, m1;
    assert_int_equal(dyn_model_arm_build(&p0, &m0), DYN_MODEL_OK);
    assert_int_equal(dyn_model_arm_build(&p1, &m1), DYN_MODEL_OK);
    uint64_t s = 0x5eedULL;
    double changed = 0;
    for (int i = 0; i < 100; i++) {
        if (i == 50) { /* the ghjc_path option: the upper arm's origin moves */
            fx_moving_ghjc(&m0);
            fx_moving_ghjc(&m1);
        }
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        for (size_t k = 6; k < 13; k++) q[k] *= 0.5; /* keep the muscle ends apart */
        dyn_lagrange_result one[2], pair[2], back[2];
        assert_int_equal(dyn_lagrange_inverse(&m0, q, qd, qdd, &one[0]), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse(&m1, q, qd, qdd, &one[1]), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse_pair(&m0, 0.145, q, qd, qdd, pair), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse_pair(&m1, 0.0, q, qd, qdd, back), DYN_LAGRANGE_OK);
        assert_memory_equal(&pair[0], &one[0], sizeof one[0]);
        assert_memory_equal(&pair[1], &one[1], sizeof one[1]);
        assert_memory_equal(&back[0], &one[1], sizeof one[1]);
        assert_memory_equal(&back[1], &one[0], sizeof one[0]);
        for (size_t k = 0; k < 13; k++) changed = fmax(changed, fabs(one[1].net[k] - one[0].net[k]));
    }
    assert_true(changed > 0.1); /* N m: the ball is in the pair's second model */
    double q[13] = {0}, qd[13] = {0}, qdd[13] = {0};
    dyn_lagrange_result out[2];
    assert_int_equal(dyn_lagrange_inverse_pair(&m0, -0.1, q, qd, qdd, out), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse_pair(&m0, NAN, q, qd, qdd, out), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse_pair(&m0, 0.1, q, qd, qdd, NULL), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse_pair(NULL, 0.1, q, qd, qdd, out), DYN_LAGRANGE_EINVAL);
}

static void test_errors(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(80.2, 0.0, 1);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    double q[13] = {0}, qd[13] = {0}, qdd[13] = {0}, mass[169], h[13], T, V;
    q[DYN_MODEL_ARM_ELBOW_FLEX] = 0.8;
    dyn_lagrange_result res;
    assert_int_equal(dyn_lagrange_inverse(NULL, q, qd, qdd, &res), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse(&md, NULL, qd, qdd, &res), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse(&md, q, NULL, qdd, &res), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, NULL, &res), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, NULL), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_mass_matrix(&md, q, NULL), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_mass_matrix(NULL, q, mass), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_mass_times(&md, q, NULL, h), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_bias(&md, q, qd, NULL), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_bias(NULL, q, qd, h), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_energy(&md, q, qd, NULL, &V), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_energy(&md, q, qd, &T, NULL), DYN_LAGRANGE_EINVAL);
    double ml[5], mv[5], mf[5];
    assert_int_equal(dyn_lagrange_muscles(NULL, q, qd, ml, mv, mf), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, NULL, qd, ml, mv, mf), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, q, NULL, ml, mv, mf), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, q, qd, NULL, mv, mf), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, q, qd, ml, NULL, mf), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, q, qd, ml, mv, NULL), DYN_LAGRANGE_EINVAL);
    qd[4] = NAN;
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &res), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, q, qd, ml, mv, mf), DYN_LAGRANGE_EINVAL);
    qd[4] = 0;
    qdd[12] = INFINITY;
    assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &res), DYN_LAGRANGE_EINVAL);
    qdd[12] = 0;
    q[0] = NAN;
    assert_int_equal(dyn_lagrange_mass_matrix(&md, q, mass), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_muscles(&md, q, qd, ml, mv, mf), DYN_LAGRANGE_EINVAL);
    assert_int_equal(dyn_lagrange_mass_times(&md, q, qd, h), DYN_LAGRANGE_EINVAL);
    q[0] = 0;

    dyn_model bad = md;
    bad.body[DYN_MODEL_ARM_FORE].mass = -1.0;
    assert_int_equal(dyn_lagrange_inverse(&bad, q, qd, qdd, &res), DYN_LAGRANGE_EMODEL);
    assert_int_equal(dyn_lagrange_mass_matrix(&bad, q, mass), DYN_LAGRANGE_EMODEL);
    assert_int_equal(dyn_lagrange_mass_times(&bad, q, qd, h), DYN_LAGRANGE_EMODEL);
    assert_int_equal(dyn_lagrange_energy(&bad, q, qd, &T, &V), DYN_LAGRANGE_EMODEL);
    assert_int_equal(dyn_lagrange_muscles(&bad, q, qd, ml, mv, mf), DYN_LAGRANGE_EMODEL);

    /* A biceps inserted exactly at its origin has no direction. */
    bad = md;
    memset(bad.muscle[DYN_MODEL_ARM_BICEPS].insertion, 0, sizeof bad.muscle[0].insertion);
    bad.muscle[DYN_MODEL_ARM_BICEPS].insertion_body = DYN_MODEL_ARM_UPPER;
    assert_int_equal(dyn_lagrange_inverse(&bad, q, qd, qdd, &res), DYN_LAGRANGE_EGEOMETRY);
    assert_int_equal(dyn_lagrange_bias(&bad, q, qd, h), DYN_LAGRANGE_EGEOMETRY);
    assert_int_equal(dyn_lagrange_muscles(&bad, q, qd, ml, mv, mf), DYN_LAGRANGE_EGEOMETRY);

    for (int c = 0; c < DYN_LAGRANGE_NSTATUS; c++) {
        assert_non_null(dyn_lagrange_strerror(c));
        assert_true(strlen(dyn_lagrange_strerror(c)) > 0);
    }
    assert_string_equal(dyn_lagrange_strerror(DYN_LAGRANGE_NSTATUS), "lagrange: unknown status");
    assert_string_equal(dyn_lagrange_strerror(-1), "lagrange: unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_simple_pendulum), cmocka_unit_test(test_moving_pivot),
        cmocka_unit_test(test_double_pendulum),
        cmocka_unit_test(test_spring_pendulum), cmocka_unit_test(test_mass_scaling),
        cmocka_unit_test(test_static_arm),      cmocka_unit_test(test_arm_muscles),
        cmocka_unit_test(test_inverse_pair),    cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
