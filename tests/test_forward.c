/* test_forward.c - forward dynamics (src/dyn/forward.c): energy conservation of the free
 * arm, the dissertation's spring pendulum against a separate integration of its Eq. 38-39,
 * a pendulum on a prescribed cart against its textbook equation, locked coordinates,
 * applied forces, and every error path.  MODEL.md 8. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <string.h>

#include "dyn/forward.h"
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

static const dyn_forward_opts TIGHT = {DYN_FORWARD_RK8PD, 1e-4, 1e-12, 1e-12, 0};

/* No muscles, no applied forces: T + V of the whole free arm (trunk flying, ball in the
 * hand) stays put over 1 s. */
static void test_energy_free_arm(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.145, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    unsigned char all[13];
    memset(all, 1, sizeof all);
    dyn_forward *f = NULL;
    assert_int_equal(dyn_forward_alloc(&md, all, &TIGHT, &f), DYN_FORWARD_OK);
    double q[13] = {0.12, -0.31, 1.07, 0.21, -0.13, -1.42, 1.31, 0.27, -1.05, 1.12, 0.22, 0.05, 0.41};
    double qd[13] = {1.3, -0.4, 0.9, 0.7, -0.5, 2.1, 3.4, -2.2, -6.5, 4.1, 2.7, -1.3, 3.9};
    double T0, V0, p0[13];
    assert_int_equal(dyn_lagrange_energy(&md, q, qd, &T0, &V0), DYN_LAGRANGE_OK);
    /* The first three rows of M qdot are the system's linear momentum (the trunk
     * translations are lab translations of everything). */
    assert_int_equal(dyn_lagrange_mass_times(&md, q, qd, p0), DYN_LAGRANGE_OK);
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);
    double tmax = T0, worst = 0;
    for (int i = 1; i <= 10; i++) {
        assert_int_equal(dyn_forward_advance(f, 0.1 * i, q, qd), DYN_FORWARD_OK);
        double T, V;
        assert_int_equal(dyn_lagrange_energy(&md, q, qd, &T, &V), DYN_LAGRANGE_OK);
        tmax = fmax(tmax, T);
        worst = fmax(worst, fabs(T + V - T0 - V0));
    }
    assert_close(dyn_forward_time(f), 1.0, 1e-12);
    /* Momentum: constant horizontally, and gravity's impulse M g t vertically. */
    double p1[13];
    assert_int_equal(dyn_lagrange_mass_times(&md, q, qd, p1), DYN_LAGRANGE_OK);
    const double total = (0.5070 + 0.0263 + 0.0161 + 0.0065) * 83.7 + 0.145;
    assert_close(p1[0], p0[0], 1e-9 * total);
    assert_close(p1[1], p0[1], 1e-9 * total);
    assert_close(p1[2], p0[2] - total * G * 1.0, 1e-9 * total);
    const double rel = worst / (fabs(T0 + V0) + tmax);
    print_message("energy drift over 1 s: %.3e J, relative %.3e (T up to %.1f J)\n", worst, rel,
                  tmax);
    assert_true(rel <= 1e-8);
    dyn_forward_free(f);
}

/* Eq. 38-39 integrated directly, a second implementation. */
typedef struct {
    double m, k, rest, c;
} spring_par;

static int eq38_39(double t, const double y[], double dydt[], void *params)
{
    (void)t;
    const spring_par *p = params;
    const double th = y[0], r = y[1], thd = y[2], rd = y[3];
    dydt[0] = thd;
    dydt[1] = rd;
    dydt[2] = -(2 * rd * thd + G * sin(th)) / r;
    dydt[3] = r * thd * thd + G * cos(th) - (p->k / p->m) * (r - p->rest) - (p->c / p->m) * rd;
    return GSL_SUCCESS;
}

static void test_spring_pendulum(void **state)
{
    (void)state;
    const spring_par sp = {1.275, 183.4, 0.648, 2.17};
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 2, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.nprim = 2;
    b.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 1, 1.0, 0};
    b.prim[1] = (dyn_model_prim){DYN_MODEL_PRIM_TRANS, 2, -1.0, 1};
    b.mass = sp.m;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    dyn_model_muscle mu;
    memset(&mu, 0, sizeof mu);
    mu.origin_body = DYN_MODEL_GROUND;
    mu.insertion_body = 0;
    mu.law.k1 = sp.k;
    mu.law.e1 = sp.rest;
    mu.law.mu = sp.c;
    assert_int_equal(dyn_model_add_muscle(&md, &mu, NULL), DYN_MODEL_OK);

    const unsigned char both[2] = {1, 1};
    dyn_forward *f = NULL;
    assert_int_equal(dyn_forward_alloc(&md, both, &TIGHT, &f), DYN_FORWARD_OK);
    double q[2] = {1.13, 0.71}, qd[2] = {-0.8, 0.35};
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);

    gsl_odeiv2_system sys = {eq38_39, NULL, 4, (void *)&sp};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-12, 1e-12);
    assert_non_null(d);
    double y[4] = {1.13, 0.71, -0.8, 0.35}, t = 0;
    for (int i = 1; i <= 8; i++) {
        const double t1 = 0.25 * i;
        assert_int_equal(gsl_odeiv2_driver_apply(d, &t, t1, y), GSL_SUCCESS);
        assert_int_equal(dyn_forward_advance(f, t1, q, qd), DYN_FORWARD_OK);
        assert_close(q[0], y[0], 1e-8);
        assert_close(q[1], y[1], 1e-8);
        assert_close(qd[0], y[2], 1e-7);
        assert_close(qd[1], y[3], 1e-7);
    }
    gsl_odeiv2_driver_free(d);
    dyn_forward_free(f);
}

/* A point pendulum (length l) hanging from a cart on lab x: coordinate 0 the cart,
 * 1 the swing angle (about y). */
static dyn_model cart_pendulum(double mc, double m, double l)
{
    dyn_model md;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&md, 2, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.nprim = 1;
    b.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_TRANS, 0, 1.0, 0};
    b.mass = mc;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    memset(&b, 0, sizeof b);
    b.parent = 0;
    b.nprim = 1;
    b.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 1, 1.0, 1};
    b.mass = m;
    b.com[2] = -l;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    return md;
}

typedef struct {
    double amp, omega, l, torque;
    int calls, fail_after;
} cart_ctx;

static int prescribe_cart(void *ctx, double t, double *q, double *qdot, double *qddot)
{
    cart_ctx *c = ctx;
    if (c->fail_after && ++c->calls > c->fail_after) return 1;
    q[0] = c->amp * sin(c->omega * t);
    qdot[0] = c->amp * c->omega * cos(c->omega * t);
    qddot[0] = -c->amp * c->omega * c->omega * sin(c->omega * t);
    q[1] = 1e9; /* a free entry: must be ignored */
    return 0;
}

static int applied_torque(void *ctx, double t, const double *q, const double *qdot,
                          double *force)
{
    (void)t;
    (void)q;
    (void)qdot;
    const cart_ctx *c = ctx;
    force[1] = c->torque;
    return 0;
}

/* Textbook: x_p = x - l sin th, z = -l cos th gives l th'' = x'' cos th - g sin th. */
static int cart_ode(double t, const double y[], double dydt[], void *params)
{
    const cart_ctx *c = params;
    const double xdd = -c->amp * c->omega * c->omega * sin(c->omega * t);
    dydt[0] = y[1];
    dydt[1] = (xdd * cos(y[0]) - G * sin(y[0])) / c->l;
    return GSL_SUCCESS;
}

static void test_prescribed_cart(void **state)
{
    (void)state;
    cart_ctx c = {0.173, 4.31, 0.587, 0.0, 0, 0};
    dyn_model md = cart_pendulum(3.2, 0.913, c.l);
    const unsigned char swing[2] = {0, 1};
    dyn_forward *f = NULL;
    assert_int_equal(dyn_forward_alloc(&md, swing, &TIGHT, &f), DYN_FORWARD_OK);
    dyn_forward_set_callbacks(f, prescribe_cart, NULL, &c);
    double q[2] = {0.0, 0.42}, qd[2] = {0.0, -1.1};
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);
    gsl_odeiv2_system sys = {cart_ode, NULL, 2, &c};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-12, 1e-12);
    double y[2] = {0.42, -1.1}, t = 0;
    for (int i = 1; i <= 5; i++) {
        const double t1 = 0.3 * i;
        assert_int_equal(gsl_odeiv2_driver_apply(d, &t, t1, y), GSL_SUCCESS);
        assert_int_equal(dyn_forward_advance(f, t1, q, qd), DYN_FORWARD_OK);
        assert_close(q[1], y[0], 1e-8);
        assert_close(qd[1], y[1], 1e-7);
        assert_close(q[0], c.amp * sin(c.omega * t1), 1e-15);
    }
    gsl_odeiv2_driver_free(d);

    /* The callback's failure stops the integration with its own status. */
    c.fail_after = 3;
    c.calls = 0;
    assert_int_equal(dyn_forward_advance(f, 2.0, q, qd), DYN_FORWARD_ECALLBACK);
    c.calls = 0;
    double qdd[2];
    c.fail_after = 0;
    assert_int_equal(dyn_forward_accel(f, 0.2, q, qd, qdd), DYN_FORWARD_OK);
    c.fail_after = 1;
    c.calls = 1;
    assert_int_equal(dyn_forward_accel(f, 0.2, q, qd, qdd), DYN_FORWARD_ECALLBACK);
    dyn_forward_free(f);
}

/* Cart locked: a simple pendulum; with an applied torque its textbook acceleration. */
static void test_locked_and_applied(void **state)
{
    (void)state;
    const double m = 0.913, l = 0.587;
    cart_ctx c = {0, 0, l, 0.731, 0, 0};
    dyn_model md = cart_pendulum(3.2, m, l);
    const unsigned char swing[2] = {0, 1};
    dyn_forward *f = NULL;
    assert_int_equal(dyn_forward_alloc(&md, swing, &TIGHT, &f), DYN_FORWARD_OK);
    uint64_t s = 0xc0ffeeULL;
    for (int i = 0; i < 50; i++) {
        double q[2] = {fx_uniform(&s, -1, 1), fx_uniform(&s, -3, 3)};
        double qd[2] = {0.0, fx_uniform(&s, -5, 5)}, qdd[2];
        dyn_forward_set_callbacks(f, NULL, NULL, NULL);
        assert_int_equal(dyn_forward_accel(f, 0.0, q, qd, qdd), DYN_FORWARD_OK);
        assert_close(qdd[1], -G * sin(q[1]) / l, 1e-12);
        assert_close(qdd[0], 0.0, 0.0);
        dyn_forward_set_callbacks(f, NULL, applied_torque, &c);
        assert_int_equal(dyn_forward_accel(f, 0.0, q, qd, qdd), DYN_FORWARD_OK);
        assert_close(qdd[1], (c.torque - m * G * l * sin(q[1])) / (m * l * l), 1e-12);
    }
    /* Locked coordinates hold their value over an advance. */
    dyn_forward_set_callbacks(f, NULL, NULL, NULL);
    double q[2] = {0.377, 0.5}, qd[2] = {0.0, 0.0};
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);
    assert_int_equal(dyn_forward_advance(f, 0.4, q, qd), DYN_FORWARD_OK);
    assert_close(q[0], 0.377, 0.0);
    assert_close(qd[0], 0.0, 0.0);
    /* Small swing from rest: cos(sqrt(g/l) t) to within the nonlinearity (0.5 rad). */
    assert_true(fabs(q[1] - 0.5 * cos(sqrt(G / l) * 0.4)) < 0.02);
    /* Either output may be NULL. */
    assert_int_equal(dyn_forward_advance(f, 0.5, NULL, NULL), DYN_FORWARD_OK);
    dyn_forward_free(f);
}

static int applied_fail(void *ctx, double t, const double *q, const double *qdot, double *force)
{
    (void)ctx;
    (void)t;
    (void)q;
    (void)qdot;
    (void)force;
    return -1;
}

static void test_errors(void **state)
{
    (void)state;
    dyn_model md = cart_pendulum(3.2, 0.913, 0.587);
    const unsigned char swing[2] = {0, 1}, none[2] = {0, 0};
    dyn_forward *f = NULL;
    assert_int_equal(dyn_forward_alloc(NULL, swing, &TIGHT, &f), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_alloc(&md, NULL, &TIGHT, &f), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_alloc(&md, swing, NULL, &f), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_alloc(&md, swing, &TIGHT, NULL), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_alloc(&md, none, &TIGHT, &f), DYN_FORWARD_ENOFREE);
    dyn_forward_opts o = TIGHT;
    o.h0 = 0;
    assert_int_equal(dyn_forward_alloc(&md, swing, &o, &f), DYN_FORWARD_EINVAL);
    o = TIGHT;
    o.epsabs = o.epsrel = 0;
    assert_int_equal(dyn_forward_alloc(&md, swing, &o, &f), DYN_FORWARD_EINVAL);
    o = TIGHT;
    o.epsrel = NAN;
    assert_int_equal(dyn_forward_alloc(&md, swing, &o, &f), DYN_FORWARD_EINVAL);
    o = TIGHT;
    o.stepper = 17;
    assert_int_equal(dyn_forward_alloc(&md, swing, &o, &f), DYN_FORWARD_EINVAL);
    dyn_model bad = md;
    bad.body[1].mass = -2;
    assert_int_equal(dyn_forward_alloc(&bad, swing, &TIGHT, &f), DYN_FORWARD_EMODEL);
    assert_null(f);
    bad = md;
    bad.body[1].offset_rate[0] = 0.2; /* a moving joint centre cannot be integrated */
    assert_int_equal(dyn_forward_alloc(&bad, swing, &TIGHT, &f), DYN_FORWARD_EMODEL);
    assert_null(f);

    /* Every stepper runs. */
    for (int st = DYN_FORWARD_RK8PD; st <= DYN_FORWARD_MSADAMS; st++) {
        o = TIGHT;
        o.stepper = st;
        o.epsabs = o.epsrel = 1e-9;
        assert_int_equal(dyn_forward_alloc(&md, swing, &o, &f), DYN_FORWARD_OK);
        double q[2] = {0, 0.3}, qd[2] = {0, 0};
        assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);
        assert_int_equal(dyn_forward_advance(f, 0.2, q, qd), DYN_FORWARD_OK);
        assert_true(q[1] < 0.3);
        dyn_forward_free(f);
    }

    o = TIGHT;
    o.max_steps = 2;
    assert_int_equal(dyn_forward_alloc(&md, swing, &o, &f), DYN_FORWARD_OK);
    double q[2] = {0, 0.3}, qd[2] = {0, 0}, qdd[2];
    assert_int_equal(dyn_forward_reset(NULL, 0.0, q, qd), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_reset(f, 0.0, NULL, qd), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_reset(f, NAN, q, qd), DYN_FORWARD_EINVAL);
    qd[1] = INFINITY;
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_EINVAL);
    qd[1] = 0;
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);
    assert_int_equal(dyn_forward_advance(f, 10.0, q, qd), DYN_FORWARD_ESTEP); /* step limit */
    assert_int_equal(dyn_forward_reset(f, 0.0, q, qd), DYN_FORWARD_OK);
    assert_int_equal(dyn_forward_advance(NULL, 1.0, q, qd), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_advance(f, 0.0, q, qd), DYN_FORWARD_EINVAL); /* not ahead */
    assert_int_equal(dyn_forward_advance(f, NAN, q, qd), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_accel(NULL, 0, q, qd, qdd), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_accel(f, 0, q, qd, NULL), DYN_FORWARD_EINVAL);
    assert_int_equal(dyn_forward_accel(f, NAN, q, qd, qdd), DYN_FORWARD_EINVAL);
    q[0] = NAN;
    assert_int_equal(dyn_forward_accel(f, 0, q, qd, qdd), DYN_FORWARD_EINVAL);
    q[0] = 0;

    dyn_forward_set_callbacks(f, NULL, applied_fail, NULL);
    assert_int_equal(dyn_forward_accel(f, 0, q, qd, qdd), DYN_FORWARD_ECALLBACK);
    assert_int_equal(dyn_forward_advance(f, 0.1, q, qd), DYN_FORWARD_ECALLBACK);
    dyn_forward_set_callbacks(f, NULL, NULL, NULL);

    /* A massless pendulum bob makes its free block singular. */
    dyn_model *own = dyn_forward_model(f);
    assert_non_null(own);
    own->body[1].mass = 0;
    assert_int_equal(dyn_forward_accel(f, 0, q, qd, qdd), DYN_FORWARD_ESINGULAR);
    assert_int_equal(dyn_forward_advance(f, 0.1, q, qd), DYN_FORWARD_ESINGULAR);
    own->body[1].mass = 0.913;
    own->body[0].offset_accel[2] = 1.0;
    assert_int_equal(dyn_forward_accel(f, 0, q, qd, qdd), DYN_FORWARD_EMODEL);
    assert_int_equal(dyn_forward_advance(f, 0.1, q, qd), DYN_FORWARD_EMODEL);
    own->body[0].offset_accel[2] = 0.0;
    /* An invalid model edited in place is caught before integrating. */
    own->body[1].mass = -1;
    assert_int_equal(dyn_forward_advance(f, 0.1, q, qd), DYN_FORWARD_EMODEL);
    assert_int_equal(dyn_forward_accel(f, 0, q, qd, qdd), DYN_FORWARD_EMODEL);
    dyn_forward_free(f);
    dyn_forward_free(NULL);
    dyn_forward_set_callbacks(NULL, NULL, NULL, NULL);
    assert_null(dyn_forward_model(NULL));
    assert_true(isnan(dyn_forward_time(NULL)));

    for (int c = 0; c < DYN_FORWARD_NSTATUS; c++) assert_true(strlen(dyn_forward_strerror(c)) > 0);
    assert_string_equal(dyn_forward_strerror(DYN_FORWARD_NSTATUS), "forward: unknown status");
    assert_string_equal(dyn_forward_strerror(-1), "forward: unknown status");
}

int main(void)
{
    gsl_set_error_handler_off(); /* the module reports through status codes */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_energy_free_arm),   cmocka_unit_test(test_spring_pendulum),
        cmocka_unit_test(test_prescribed_cart),   cmocka_unit_test(test_locked_and_applied),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
