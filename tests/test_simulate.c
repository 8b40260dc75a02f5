/* test_simulate.c - the forward-simulation driver (src/sim/simulate.c, MODEL.md 8): the
 * arm locked but for the elbow, with a hand-held 10 lb load, against the textbook compound
 * pendulum integrated here; biceps and triceps by the law of cosines (MODEL.md 5) with the
 * dissertation's constants switch at 2.3 rad, against a separate integration with its own
 * switch location; a prescribed coordinate; r and RMS against a second implementation;
 * every error path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/forward.h"
#include "dyn_fixtures.h"
#include "sim/simulate.h"

static const double G = 9.81;
static const double LB = 0.45359237;

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

static const dyn_forward_opts TIGHT = {DYN_FORWARD_RK8PD, 1e-4, 1e-11, 1e-11, 0};

/* The elbow pendulum of the test, closed forms: forearm and hand cylinders and the load
 * on the forearm's axis below the elbow. */
typedef struct {
    double inertia, moment;  /* about the hinge: sum I, sum m d */
    double l4, ib, it;       /* law of cosines of MODEL.md 5 */
    dyn_muscle_law bic, tri; /* current constants (hill off) */
} elbow_par;

static elbow_par elbow_closed_form(const dyn_model_arm_param *p, double load)
{
    elbow_par e;
    memset(&e, 0, sizeof e);
    const double mf = p->frac_fore * p->body_mass, mh = p->frac_hand * p->body_mass;
    const double l5 = p->fore_length, l7 = p->hand_length;
    const double If = mf * (3 * p->fore_radius * p->fore_radius + l5 * l5) / 12.0 +
                      mf * 0.25 * l5 * l5;
    const double dh = l5 + 0.5 * l7;
    const double Ih = mh * (3 * p->hand_radius * p->hand_radius + l7 * l7) / 12.0 + mh * dh * dh;
    e.inertia = If + Ih + load * (l5 + l7) * (l5 + l7);
    e.moment = mf * 0.5 * l5 + mh * dh + load * (l5 + l7);
    e.l4 = p->upper_length;
    e.ib = 0.02;
    e.it = 0.02;
    return e;
}

static double law_tension(const dyn_muscle_law *m, double l, double ld)
{
    return m->k1 * (l - m->e1) + m->k2 * (l - m->e2) + m->mu * ld;
}

static int elbow_ode(double t, const double y[], double dydt[], void *params)
{
    (void)t;
    const elbow_par *e = params;
    const double ph = y[0], w = y[1];
    const double lb = sqrt(e->l4 * e->l4 + e->ib * e->ib + 2 * e->l4 * e->ib * cos(ph));
    const double lt = sqrt(e->l4 * e->l4 + e->it * e->it - 2 * e->l4 * e->it * cos(ph));
    const double db = -e->l4 * e->ib * sin(ph) / lb, dt = e->l4 * e->it * sin(ph) / lt;
    const double qb = -law_tension(&e->bic, lb, db * w) * db;
    const double qt = -law_tension(&e->tri, lt, dt * w) * dt;
    dydt[0] = w;
    dydt[1] = (qb + qt - e->moment * G * sin(ph)) / e->inertia;
    return GSL_SUCCESS;
}

/* Locked state of the arm: the humerus hangs, the hinge axis stays horizontal whatever
 * the trunk's and the humerus's rotations about the vertical. */
static void arm_state(double *q, double elbow)
{
    const double q0[13] = {0.113, -0.247, 1.021, 0, 0, -1.37, 0, 0, 0.61, 0, 0, 0, 0.4};
    memcpy(q, q0, sizeof q0);
    q[DYN_MODEL_ARM_ELBOW_FLEX] = elbow;
}

static sim_simulate_config elbow_config(const unsigned char *free_mask, const unsigned char *locked)
{
    sim_simulate_config c;
    memset(&c, 0, sizeof c);
    c.free_mask = free_mask;
    c.locked_mask = locked;
    c.load_body = DYN_MODEL_ARM_BALL;
    c.load_mass = 10 * LB;
    c.ode = TIGHT;
    c.switch_tol = 1e-10;
    return c;
}

enum { NF = 145, NS = 361 };

static void test_elbow_pendulum(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    elbow_par e = elbow_closed_form(&p, 10 * LB);

    double t[NF], truth[NF];
    gsl_odeiv2_system sys = {elbow_ode, NULL, 2, &e};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-12, 1e-12);
    double y[2] = {0.55, 0.0}, tt = 0.0;
    for (size_t i = 0; i < NF; i++) {
        t[i] = i / 120.0;
        if (i) assert_int_equal(gsl_odeiv2_driver_apply(d, &tt, t[i], y), GSL_SUCCESS);
        truth[i] = y[0];
    }
    gsl_odeiv2_driver_free(d);

    /* Measured: the truth plus a known disturbance, and locked coordinates that wander
     * (they must be held at frame 0). */
    double *qm = calloc(NF * 13, sizeof *qm), *qs = calloc(NF * 13, sizeof *qs);
    double *qds = calloc(NF * 13, sizeof *qds);
    for (size_t i = 0; i < NF; i++) {
        arm_state(qm + i * 13, truth[i] + 0.013 * sin(7.1 * t[i]));
        if (i) qm[i * 13 + DYN_MODEL_ARM_GH_ABD] = 0.2 * t[i];
    }
    qm[DYN_MODEL_ARM_ELBOW_FLEX] = 0.55;
    unsigned char fr[13] = {0}, lk[13];
    fr[DYN_MODEL_ARM_ELBOW_FLEX] = 1;
    memset(lk, 1, sizeof lk);
    lk[DYN_MODEL_ARM_ELBOW_FLEX] = 0;
    sim_simulate_config c = elbow_config(fr, lk);
    const double qd0[13] = {0};
    c.qdot0 = qd0;
    sim_simulate_report rep;
    assert_int_equal(sim_simulate_run(&md, &c, t, NF, qm, qs, qds, &rep), SIM_SIMULATE_OK);
    assert_int_equal(rep.nframe_done, NF);
    double ss = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (size_t i = 0; i < NF; i++) {
        assert_close(qs[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX], truth[i], 1e-8);
        for (size_t k = 0; k < 13; k++)
            if (k != DYN_MODEL_ARM_ELBOW_FLEX) {
                assert_close(qs[i * 13 + k], qm[k], 0.0);
                assert_close(qds[i * 13 + k], 0.0, 0.0);
            }
        const double a = qs[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX], b = qm[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX];
        ss += (a - b) * (a - b);
        sa += a;
        sb += b;
        saa += a * a;
        sbb += b * b;
        sab += a * b;
    }
    /* Second implementation: the one-pass textbook formula. */
    const double n = NF;
    const double r = (n * sab - sa * sb) / sqrt((n * saa - sa * sa) * (n * sbb - sb * sb));
    assert_close(rep.rms[DYN_MODEL_ARM_ELBOW_FLEX], sqrt(ss / n), 1e-9);
    assert_close(rep.pearson_r[DYN_MODEL_ARM_ELBOW_FLEX], r, 1e-9);
    assert_true(rep.pearson_r[DYN_MODEL_ARM_ELBOW_FLEX] > 0.99 && rep.pearson_r[DYN_MODEL_ARM_ELBOW_FLEX] < 1);
    assert_true(isnan(rep.rms[DYN_MODEL_ARM_GH_ABD]) && isnan(rep.pearson_r[DYN_MODEL_ARM_GH_ABD]));
    assert_close(rep.switch_tol, 1e-10, 0.0);
    assert_close(rep.ode.epsrel, 1e-11, 0.0);
    assert_true(isnan(rep.switch_time[0]));
    /* The caller's model is untouched (the load acted on a copy). */
    assert_close(md.body[DYN_MODEL_ARM_BALL].mass, 0.0, 0.0);
    free(qm);
    free(qs);
    free(qds);
}

/* Biceps and triceps constants switched at 2.3 rad of flexion (dissertation 5.1.1). */
static void test_phase_switch(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 1);
    const dyn_muscle_law zero = {0};
    for (int i = 0; i < DYN_MODEL_ARM_NMUSCLE; i++) p.muscle[i].law = zero;
    dyn_muscle_law bic = zero, tri = zero, bic2 = zero, tri2 = zero;
    bic.k1 = 4413.0;
    bic.mu = 15.0;
    tri.k1 = 310.0;
    tri.e1 = 0.26;
    tri.mu = 9.0;
    bic2.k1 = 1500.0;
    bic2.mu = 3900.0;
    tri2.k1 = 4100.0;
    tri2.e1 = 0.26;
    tri2.mu = 5200.0;
    p.muscle[DYN_MODEL_ARM_BICEPS].law = bic;
    p.muscle[DYN_MODEL_ARM_TRICEPS].law = tri;
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    elbow_par e = elbow_closed_form(&p, 10 * LB);
    e.bic = bic;
    e.tri = tri;

    /* Second implementation: fixed output grid, the crossing bisected on the grid cell. */
    double t[NS], truth[NS], tswitch = NAN;
    const double noop_at[2] = {1.7001, 1.7}; /* within one frame, listed out of order */
    double tnoop[2] = {NAN, NAN};
    gsl_odeiv2_system sys = {elbow_ode, NULL, 2, &e};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-12, 1e-12);
    double y[2] = {0.55, 0.0}, tt = 0.0;
    truth[0] = y[0];
    t[0] = 0;
    for (size_t i = 1; i < NS; i++) {
        t[i] = i / 120.0;
        double y0[2] = {y[0], y[1]}, t0 = tt;
        assert_int_equal(gsl_odeiv2_driver_apply(d, &tt, t[i], y), GSL_SUCCESS);
        for (int c2 = 0; c2 < 2; c2++) { /* crossings that change nothing */
            if (!isnan(tnoop[c2]) || y[0] < noop_at[c2]) continue;
            double lo = t0, hi = t[i];
            for (int it = 0; it < 60; it++) {
                const double mid = 0.5 * (lo + hi);
                double ym[2] = {y0[0], y0[1]}, tm = t0;
                gsl_odeiv2_driver_reset(d);
                assert_int_equal(gsl_odeiv2_driver_apply(d, &tm, mid, ym), GSL_SUCCESS);
                if (ym[0] >= noop_at[c2]) hi = mid; else lo = mid;
            }
            tnoop[c2] = hi;
            gsl_odeiv2_driver_reset(d);
            y[0] = y0[0];
            y[1] = y0[1];
            tt = t0;
            assert_int_equal(gsl_odeiv2_driver_apply(d, &tt, t[i], y), GSL_SUCCESS);
        }
        if (isnan(tswitch) && y[0] >= 2.3) {
            double lo = t0, hi = t[i];
            for (int it = 0; it < 60; it++) {
                const double mid = 0.5 * (lo + hi);
                double ym[2] = {y0[0], y0[1]}, tm = t0;
                gsl_odeiv2_driver_reset(d);
                assert_int_equal(gsl_odeiv2_driver_apply(d, &tm, mid, ym), GSL_SUCCESS);
                if (ym[0] >= 2.3) hi = mid; else lo = mid;
            }
            tswitch = hi;
            double ys[2] = {y0[0], y0[1]}, ts = t0;
            gsl_odeiv2_driver_reset(d);
            assert_int_equal(gsl_odeiv2_driver_apply(d, &ts, tswitch, ys), GSL_SUCCESS);
            e.bic = bic2;
            e.tri = tri2;
            gsl_odeiv2_driver_reset(d);
            y[0] = ys[0];
            y[1] = ys[1];
            tt = ts;
            assert_int_equal(gsl_odeiv2_driver_apply(d, &tt, t[i], y), GSL_SUCCESS);
        }
        truth[i] = y[0];
    }
    gsl_odeiv2_driver_free(d);
    assert_false(isnan(tswitch));
    double top = 0;
    for (size_t i = 0; i < NS; i++) top = fmax(top, truth[i]);
    print_message("switch at %.6f s; top %.4f rad, final flexion %.4f rad\n", tswitch, top, truth[NS - 1]);
    assert_true(truth[NS - 1] < 2.3); /* the controlled descent of the dissertation */

    double *qm = calloc(NS * 13, sizeof *qm), *qs = calloc(NS * 13, sizeof *qs);
    for (size_t i = 0; i < NS; i++) arm_state(qm + i * 13, truth[i]);
    unsigned char fr[13] = {0}, lk[13];
    fr[DYN_MODEL_ARM_ELBOW_FLEX] = 1;
    memset(lk, 1, sizeof lk);
    lk[DYN_MODEL_ARM_ELBOW_FLEX] = 0;
    sim_simulate_config c = elbow_config(fr, lk);
    const double qd0[13] = {0};
    c.qdot0 = qd0;
    /* The last two put in the law already there, both within one frame interval: their
     * times are located in order, nothing changes. */
    sim_simulate_switch sw[4] = {
        {DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_ELBOW_FLEX, 2.3, 1, bic2},
        {DYN_MODEL_ARM_TRICEPS, DYN_MODEL_ARM_ELBOW_FLEX, 2.3, 1, tri2},
        {DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_ELBOW_FLEX, noop_at[0], 1, bic},
        {DYN_MODEL_ARM_TRICEPS, DYN_MODEL_ARM_ELBOW_FLEX, noop_at[1], 1, tri},
    };
    c.switches = sw;
    c.nswitch = 4;
    sim_simulate_report rep;
    assert_int_equal(sim_simulate_run(&md, &c, t, NS, qm, qs, NULL, &rep), SIM_SIMULATE_OK);
    assert_close(rep.switch_time[0], tswitch, 1e-9);
    assert_close(rep.switch_time[1], tswitch, 1e-9);
    assert_close(rep.switch_time[2], tnoop[0], 1e-9);
    assert_close(rep.switch_time[3], tnoop[1], 1e-9);
    assert_true(rep.switch_time[3] < rep.switch_time[2]);
    assert_true(floor(rep.switch_time[3] * 120) == floor(rep.switch_time[2] * 120));
    for (size_t i = 0; i < NS; i++) assert_close(qs[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX], truth[i], 1e-7);
    assert_true(rep.rms[DYN_MODEL_ARM_ELBOW_FLEX] < 1e-7);
    assert_true(rep.pearson_r[DYN_MODEL_ARM_ELBOW_FLEX] > 1 - 1e-12);

    /* A falling switch that already holds at the start fires at t[0]. */
    sw[1].rising = 0;
    sw[1].threshold = 0.9;
    sw[1].law = tri;
    assert_int_equal(sim_simulate_run(&md, &c, t, NS, qm, qs, NULL, &rep), SIM_SIMULATE_OK);
    assert_close(rep.switch_time[1], 0.0, 0.0);
    assert_close(rep.switch_time[0], tswitch, 1e-9);
    free(qm);
    free(qs);
}

/* GH abduction prescribed from measured samples (spline), elbow free; against dyn_forward
 * with the same motion as an analytic callback. */
typedef struct {
    double a0, a1, w;
} abd_ctx;

static int abd_exact(void *vctx, double tm, double *q, double *qdot, double *qddot)
{
    const abd_ctx *c = vctx;
    q[DYN_MODEL_ARM_GH_ABD] = c->a0 + c->a1 * sin(c->w * tm);
    qdot[DYN_MODEL_ARM_GH_ABD] = c->a1 * c->w * cos(c->w * tm);
    qddot[DYN_MODEL_ARM_GH_ABD] = -c->a1 * c->w * c->w * sin(c->w * tm);
    return 0;
}

static void test_prescribed(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(91.3, 0.0, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    const abd_ctx ac = {0.31, 0.22, 3.7};
    enum { N = 241 };
    double *t = malloc(N * sizeof *t), *qm = calloc(N * 13, sizeof *qm);
    double *qs = calloc(N * 13, sizeof *qs);
    for (size_t i = 0; i < N; i++) {
        t[i] = 0.05 + i / 480.0;
        arm_state(qm + i * 13, 0.8);
        double qd[13], qdd[13];
        abd_exact((void *)&ac, t[i], qm + i * 13, qd, qdd);
    }
    unsigned char fr[13] = {0}, lk[13];
    fr[DYN_MODEL_ARM_ELBOW_FLEX] = 1;
    memset(lk, 1, sizeof lk);
    lk[DYN_MODEL_ARM_ELBOW_FLEX] = 0;
    lk[DYN_MODEL_ARM_GH_ABD] = 0;
    sim_simulate_config c = elbow_config(fr, lk);
    c.load_mass = 5 * LB;
    sim_simulate_report rep;
    assert_int_equal(sim_simulate_run(&md, &c, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_OK);

    md.body[DYN_MODEL_ARM_BALL].mass = 5 * LB;
    dyn_forward *f = NULL;
    assert_int_equal(dyn_forward_alloc(&md, fr, &TIGHT, &f), DYN_FORWARD_OK);
    dyn_forward_set_callbacks(f, abd_exact, NULL, (void *)&ac);
    double q[13], qd[13] = {0}, qdd[13];
    memcpy(q, qm, sizeof q);
    abd_exact((void *)&ac, t[0], q, qd, qdd);
    assert_int_equal(dyn_forward_reset(f, t[0], q, qd), DYN_FORWARD_OK);
    double worst = 0;
    for (size_t i = 1; i < N; i++) {
        assert_int_equal(dyn_forward_advance(f, t[i], q, qd), DYN_FORWARD_OK);
        worst = fmax(worst, fabs(qs[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX] - q[DYN_MODEL_ARM_ELBOW_FLEX]));
        assert_close(qs[i * 13 + DYN_MODEL_ARM_GH_ABD], qm[i * 13 + DYN_MODEL_ARM_GH_ABD], 1e-12);
    }
    /* The natural spline's zero end accelerations differ from the sine's: that, not the
     * interior interpolation error (h^4), sets the bound. */
    print_message("spline vs analytic prescription: %.3g rad\n", worst);
    assert_true(worst < 2e-4);
    /* The swing was real: the elbow moved. */
    assert_true(fabs(q[DYN_MODEL_ARM_ELBOW_FLEX] - 0.8) > 0.05);
    dyn_forward_free(f);
    free(t);
    free(qm);
    free(qs);
}

static void test_agreement(void **state)
{
    (void)state;
    const double a[5] = {1.5, 2.5, NAN, 4.0, 3.0}, b[5] = {1.0, 3.0, 7.0, INFINITY, 2.0};
    double r, rms;
    assert_int_equal(sim_simulate_agreement(a, b, 5, 1, &r, &rms), SIM_SIMULATE_OK);
    /* pairs (1.5,1) (2.5,3) (3,2): means 7/3, 2 */
    const double sab = (1.5 - 7.0 / 3) * -1 + (2.5 - 7.0 / 3) * 1 + (3 - 7.0 / 3) * 0;
    const double saa = pow(1.5 - 7.0 / 3, 2) + pow(2.5 - 7.0 / 3, 2) + pow(3 - 7.0 / 3, 2);
    assert_close(r, sab / sqrt(saa * 2.0), 1e-14);
    assert_close(rms, sqrt((0.25 + 0.25 + 1.0) / 3), 1e-14);
    const double c[3] = {2, 2, 2};
    assert_int_equal(sim_simulate_agreement(a, c, 3, 1, &r, &rms), SIM_SIMULATE_OK);
    assert_true(isnan(r));
    assert_int_equal(sim_simulate_agreement(a + 2, c, 1, 1, &r, &rms), SIM_SIMULATE_OK);
    assert_true(isnan(r) && isnan(rms));
    assert_int_equal(sim_simulate_agreement(NULL, c, 3, 1, &r, &rms), SIM_SIMULATE_EINVAL);
    assert_int_equal(sim_simulate_agreement(a, c, 3, 0, &r, &rms), SIM_SIMULATE_EINVAL);
}

static void test_errors(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 0);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    enum { N = 25 };
    double t[N], qm[N * 13], qs[N * 13];
    for (size_t i = 0; i < N; i++) {
        t[i] = i / 100.0;
        arm_state(qm + i * 13, 0.55);
    }
    unsigned char fr[13] = {0}, lk[13], none[13] = {0};
    fr[DYN_MODEL_ARM_ELBOW_FLEX] = 1;
    memset(lk, 1, sizeof lk);
    lk[DYN_MODEL_ARM_ELBOW_FLEX] = 0;
    sim_simulate_config c = elbow_config(fr, lk);
    sim_simulate_report rep;
    assert_int_equal(sim_simulate_run(&md, &c, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_OK);
    assert_int_equal(sim_simulate_run(NULL, &c, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    assert_int_equal(sim_simulate_run(&md, NULL, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    assert_int_equal(sim_simulate_run(&md, &c, NULL, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    assert_int_equal(sim_simulate_run(&md, &c, t, N, NULL, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    assert_int_equal(sim_simulate_run(&md, &c, t, N, qm, NULL, NULL, &rep), SIM_SIMULATE_EINVAL);
    assert_int_equal(sim_simulate_run(&md, &c, t, N, qm, qs, NULL, NULL), SIM_SIMULATE_EINVAL);

    sim_simulate_config b = c;
    b.locked_mask = NULL;
    b.free_mask = NULL;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    b = c;
    unsigned char both[13];
    memset(both, 1, sizeof both); /* the elbow locked and free */
    b.locked_mask = both;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ECONFLICT);
    b = c;
    b.free_mask = none;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ENOFREE);
    b = c;
    b.load_mass = -2.3;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EMASS);
    b.load_mass = NAN;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EMASS);
    b = c;
    b.load_body = DYN_MODEL_ARM_HAND; /* a cylinder, not a point */
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ELOAD);
    b.load_body = 9;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ELOAD);
    b.load_body = -1;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ELOAD);
    b.load_body = -2;
    b.load_mass = 0;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ELOAD);
    b.load_body = -1; /* no load */
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_OK);
    assert_int_equal(sim_simulate_run(&md, &c, t, 2, qm, qs, NULL, &rep), SIM_SIMULATE_ETIME);
    double tb[N];
    memcpy(tb, t, sizeof tb);
    tb[7] = tb[6];
    assert_int_equal(sim_simulate_run(&md, &c, tb, N, qm, qs, NULL, &rep), SIM_SIMULATE_ETIME);
    tb[7] = NAN;
    assert_int_equal(sim_simulate_run(&md, &c, tb, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    qm[40] = INFINITY;
    assert_int_equal(sim_simulate_run(&md, &c, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    qm[40] = qm[40 + 13];
    double bad0[13] = {0};
    bad0[3] = NAN;
    b = c;
    b.q0 = bad0;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    b = c;
    b.qdot0 = bad0;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);

    /* Switches: a muscle the rigid model lacks, a bad coordinate, a bad law, too many. */
    sim_simulate_switch sw;
    memset(&sw, 0, sizeof sw);
    sw.coord = DYN_MODEL_ARM_ELBOW_FLEX;
    sw.threshold = 2.3;
    sw.rising = 1;
    b = c;
    b.switches = &sw;
    b.nswitch = 1;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ESWITCH);
    dyn_model_arm_param pm = fx_arm(83.7, 0.0, 1);
    dyn_model mm;
    assert_int_equal(dyn_model_arm_build(&pm, &mm), DYN_MODEL_OK);
    sw.law = pm.muscle[0].law;
    assert_int_equal(sim_simulate_run(&mm, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_OK);
    sw.coord = 13;
    assert_int_equal(sim_simulate_run(&mm, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ESWITCH);
    sw.coord = DYN_MODEL_ARM_ELBOW_FLEX;
    sw.law.k1 = -1;
    assert_int_equal(sim_simulate_run(&mm, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ESWITCH);
    sw.law = pm.muscle[0].law;
    sw.threshold = NAN;
    assert_int_equal(sim_simulate_run(&mm, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ESWITCH);
    sw.threshold = 2.3;
    b.nswitch = SIM_SIMULATE_MAX_SWITCHES + 1;
    assert_int_equal(sim_simulate_run(&mm, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ESWITCH);
    b.nswitch = 1;
    b.switches = NULL;
    assert_int_equal(sim_simulate_run(&mm, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_ESWITCH);

    b = c;
    b.switch_tol = 0;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    b = c;
    b.max_speed = -1;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    b = c;
    b.ode.h0 = 0;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EINVAL);
    dyn_model bad = md;
    bad.body[1].mass = -1;
    assert_int_equal(sim_simulate_run(&bad, &c, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EMODEL);

    /* Divergence: the step limit, and a speed above the limit; the frames before stay. */
    b = c;
    b.ode.max_steps = 1;
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EDIVERGE);
    assert_int_equal(rep.forward_status, DYN_FORWARD_ESTEP);
    assert_int_equal(rep.nframe_done, 1);
    b = c;
    b.max_speed = 0.5; /* rad/s: the swing from 0.55 rad passes it */
    assert_int_equal(sim_simulate_run(&md, &b, t, N, qm, qs, NULL, &rep), SIM_SIMULATE_EDIVERGE);
    assert_true(rep.nframe_done > 1 && rep.nframe_done < N);

    /* A free coordinate without inertia: singular. */
    dyn_model sg;
    const double g[3] = {0, 0, -G};
    assert_int_equal(dyn_model_init(&sg, 1, g), DYN_MODEL_OK);
    dyn_model_body bd;
    memset(&bd, 0, sizeof bd);
    bd.parent = DYN_MODEL_GROUND;
    bd.nprim = 1;
    bd.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 1, 1.0, 0};
    assert_int_equal(dyn_model_add_body(&sg, &bd, NULL), DYN_MODEL_OK);
    memset(&bd, 0, sizeof bd); /* the point at the end of a massless rod */
    bd.parent = 0;
    bd.offset[2] = -0.43;
    assert_int_equal(dyn_model_add_body(&sg, &bd, NULL), DYN_MODEL_OK);
    const unsigned char one[1] = {1};
    sim_simulate_config s1 = elbow_config(one, NULL);
    s1.load_body = 1;
    s1.load_mass = 0;
    double q1[N];
    for (size_t i = 0; i < N; i++) q1[i] = 0.1 * i;
    assert_int_equal(sim_simulate_run(&sg, &s1, t, N, q1, qs, NULL, &rep), SIM_SIMULATE_ESINGULAR);
    assert_int_equal(rep.forward_status, DYN_FORWARD_ESINGULAR);
    /* With the load it swings: and the initial slope of the measured data (the spline's)
     * starts it, 1 rad/s. */
    s1.load_mass = 1.7;
    double qd1[N];
    assert_int_equal(sim_simulate_run(&sg, &s1, t, N, q1, qs, qd1, &rep), SIM_SIMULATE_OK);
    assert_close(qd1[0], 10.0, 1e-9);

    for (int k = 0; k < SIM_SIMULATE_NSTATUS; k++) assert_true(strlen(sim_simulate_strerror(k)) > 0);
    assert_string_equal(sim_simulate_strerror(SIM_SIMULATE_NSTATUS), "simulate: unknown status");
    assert_string_equal(sim_simulate_strerror(-1), "simulate: unknown status");
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elbow_pendulum), cmocka_unit_test(test_phase_switch),
        cmocka_unit_test(test_prescribed),     cmocka_unit_test(test_agreement),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
