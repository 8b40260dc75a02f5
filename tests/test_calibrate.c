/* test_calibrate.c - fitting muscle constants (src/sim/calibrate.c, MODEL.md 8): synthetic
 * data generated here with known constants (moments by dyn_lagrange_inverse with the true
 * laws, switched per frame by the test's own latch; motion by sim_simulate_run with the true laws)
 * are fitted back: within 1 % without noise, and with noise within the reported standard
 * errors (a Monte Carlo coverage check for the moments fit, a 3-SE check for the motion
 * fit); non-convergence is a status and writes nothing; every error path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/lagrange.h"
#include "dyn_fixtures.h"
#include "sim/calibrate.h"
#include "sim/simulate.h"

static const double LB = 0.45359237;

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

static double gauss(uint64_t *s)
{
    const double u1 = fx_uniform(s, 1e-300, 1.0), u2 = fx_uniform(s, 0.0, 1.0);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static const sim_calibrate_opts OPTS = {200, 1e-10, 1e-10, 1e-12, 1e-5};
/* Through the integrator (local error 1e-10): a central-difference step of 1e-4 in u keeps
 * the Jacobian's noise (1e-10 / 1e-4) and truncation (1e-8) small, and the stopping tests
 * need not go below what the simulated angles can resolve. */
static const sim_calibrate_opts MOTION_OPTS = {100, 1e-8, 1e-8, 1e-10, 1e-4};

/* ---- moments --------------------------------------------------------------------- */

enum { MF = 240, MT = 3 };

typedef struct {
    dyn_model base, switched;        /* the true laws before and after the switch */
    double q[MF * 13], qd[MF * 13];
    double target[MF * MT];
    sim_calibrate_target tg[MT];
    sim_simulate_switch sw;
    sim_calibrate_param par[8];
    double truth[8];
} moment_case;

static void moment_case_init(moment_case *mc)
{
    memset(mc, 0, sizeof *mc);
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 1);
    dyn_muscle_law *b = &p.muscle[DYN_MODEL_ARM_BICEPS].law;
    b->e1 = 0.9 * 0.27;
    b->e2 = 1.05 * 0.27;
    b->k1 = 1873.0;
    b->k2 = 9420.0;
    b->mu = 311.0;
    p.muscle[DYN_MODEL_ARM_TRICEPS].law.k1 = 5120.0;
    p.muscle[DYN_MODEL_ARM_TRICEPS].law.mu = 1377.0;
    p.muscle[DYN_MODEL_ARM_INFRASPINATUS].law.k1 = 2890.0;
    assert_int_equal(dyn_model_arm_build(&p, &mc->base), DYN_MODEL_OK);
    dyn_model_arm_param p2 = p;
    p2.muscle[DYN_MODEL_ARM_BICEPS].law.k1 = 4410.0;
    p2.muscle[DYN_MODEL_ARM_BICEPS].law.mu = 820.0;
    assert_int_equal(dyn_model_arm_build(&p2, &mc->switched), DYN_MODEL_OK);
    mc->sw = (sim_simulate_switch){DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_ELBOW_FLEX, 1.2, 1, p2.muscle[DYN_MODEL_ARM_BICEPS].law};
    mc->sw.law.k1 = 1000; /* the fit's starting law; its k1 and mu are fitted */
    mc->sw.law.mu = 100;

    int on = 0;
    for (size_t i = 0; i < MF; i++) {
        const double t = 2.0 * i / MF;
        double *q = mc->q + i * 13, *qd = mc->qd + i * 13;
        uint64_t s = 0x99ULL + i;
        double dummy[13];
        fx_state(&s, 13, q, qd, dummy);
        for (int k = 0; k < 13; k++) {
            q[k] *= 0.3;
            qd[k] *= 0.1;
        }
        q[DYN_MODEL_ARM_ELBOW_FLEX] = 0.6 + 0.5 * t + 0.25 * sin(9 * t);
        qd[DYN_MODEL_ARM_ELBOW_FLEX] = 0.5 + 2.25 * cos(9 * t);
        q[DYN_MODEL_ARM_GH_AXIAL] = -1.2 + 0.9 * sin(4.1 * t);
        qd[DYN_MODEL_ARM_GH_AXIAL] = 0.9 * 4.1 * cos(4.1 * t);
        if (q[DYN_MODEL_ARM_ELBOW_FLEX] >= 1.2) on = 1;
        const double zero[13] = {0};
        dyn_lagrange_result r;
        assert_int_equal(dyn_lagrange_inverse(on ? &mc->switched : &mc->base, q, qd, zero, &r),
                         DYN_LAGRANGE_OK);
        mc->target[i * MT + 0] = r.muscle_q[DYN_MODEL_ARM_BICEPS][DYN_MODEL_ARM_ELBOW_FLEX];
        mc->target[i * MT + 1] = r.muscle_q[DYN_MODEL_ARM_TRICEPS][DYN_MODEL_ARM_ELBOW_FLEX];
        mc->target[i * MT + 2] = r.muscle_q[DYN_MODEL_ARM_INFRASPINATUS][DYN_MODEL_ARM_GH_AXIAL];
    }
    mc->tg[0] = (sim_calibrate_target){DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_ELBOW_FLEX};
    mc->tg[1] = (sim_calibrate_target){DYN_MODEL_ARM_TRICEPS, DYN_MODEL_ARM_ELBOW_FLEX};
    mc->tg[2] = (sim_calibrate_target){DYN_MODEL_ARM_INFRASPINATUS, DYN_MODEL_ARM_GH_AXIAL};
    const sim_calibrate_param par[8] = {
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_K1, -1, 0, 20000, 900},
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_K2, -1, 0, 50000, 20000},
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_MU, -1, 0, 5000, 100},
        {DYN_MODEL_ARM_TRICEPS, SIM_CALIBRATE_K1, -1, 0, 20000, 9000},
        {DYN_MODEL_ARM_TRICEPS, SIM_CALIBRATE_MU, -1, 0, 5000, 2500},
        {DYN_MODEL_ARM_INFRASPINATUS, SIM_CALIBRATE_K1, -1, 0, 20000, 1000},
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_K1, 0, 0, 20000, 1000},
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_MU, 0, 0, 5000, 100},
    };
    memcpy(mc->par, par, sizeof par);
    const double truth[8] = {1873, 9420, 311, 5120, 1377, 2890, 4410, 820};
    memcpy(mc->truth, truth, sizeof truth);
}

static void test_moments_exact(void **state)
{
    (void)state;
    moment_case *mc = malloc(sizeof *mc);
    moment_case_init(mc);
    /* The base model the fit starts from: default laws (not the truth). */
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 1);
    p.muscle[DYN_MODEL_ARM_BICEPS].law.e1 = 0.9 * 0.27;
    p.muscle[DYN_MODEL_ARM_BICEPS].law.e2 = 1.05 * 0.27;
    dyn_model start;
    assert_int_equal(dyn_model_arm_build(&p, &start), DYN_MODEL_OK);
    sim_calibrate_report rep;
    dyn_model fitted;
    sim_simulate_switch fsw;
    double *res = malloc(MF * MT * sizeof *res);
    assert_int_equal(sim_calibrate_fit_moments(&start, mc->q, mc->qd, MF, mc->tg, MT, mc->target, &mc->sw,
                                     1, mc->par, 8, NULL, &OPTS, &rep, &fitted, &fsw, res),
                     SIM_CALIBRATE_OK);
    double ss = 0, big = 0;
    for (size_t i = 0; i < MF * MT; i++) {
        ss += res[i] * res[i];
        big = fmax(big, fabs(mc->target[i]));
    }
    for (size_t i = 0; i < MF * MT; i++) assert_true(fabs(res[i]) <= 1e-9 * big);
    assert_close(0.5 * ss, rep.cost, 1e-12 * rep.cost + 1e-300);
    free(res);
    assert_true(rep.converged);
    assert_int_equal(rep.nresid, MF * MT);
    assert_int_equal(rep.dof, MF * MT - 8);
    for (int j = 0; j < 8; j++) {
        print_message("param %d: %.6f (true %.0f) se %.2e\n", j, rep.value[j], mc->truth[j],
                      rep.se[j]);
        assert_true(fabs(rep.value[j] - mc->truth[j]) <= 0.01 * mc->truth[j]);
        assert_false(rep.at_bound[j]);
    }
    assert_true(rep.cost < 1e-12 * rep.initial_cost);
    /* The fitted model and switch carry the values. */
    assert_true(fitted.muscle[DYN_MODEL_ARM_BICEPS].law.k1 == rep.value[0]);
    assert_true(fitted.muscle[DYN_MODEL_ARM_BICEPS].law.k2 == rep.value[1]);
    assert_true(fitted.muscle[DYN_MODEL_ARM_TRICEPS].law.mu == rep.value[4]);
    assert_true(fsw.law.k1 == rep.value[6] && fsw.law.mu == rep.value[7]);
    assert_true(fitted.muscle[DYN_MODEL_ARM_DELTOID].law.k1 == start.muscle[DYN_MODEL_ARM_DELTOID].law.k1);
    free(mc);
}

/* Noise on the targets: the fraction of |fit - truth| <= se over many draws is the normal
 * 68.3 % (the problem is linear in the constants, so the standard errors are exact).  One
 * noise level for all targets unweighted, or a level per target with weights 1 / sd^2:
 * the cases the standard errors' formula covers. */
static double coverage(moment_case *mc, int hetero, double *zmax)
{
    double *clean = malloc(MF * MT * sizeof *clean);
    memcpy(clean, mc->target, MF * MT * sizeof *clean);
    double big = 0, sd[MT], w[MT];
    for (size_t i = 0; i < MF * MT; i++) big = fmax(big, fabs(clean[i]));
    for (int j = 0; j < MT; j++) {
        double sj = 0;
        for (size_t i = 0; i < MF; i++) sj = fmax(sj, fabs(clean[i * MT + j]));
        sd[j] = 0.0003 * (hetero ? sj : big);
        w[j] = 1.0 / (sd[j] * sd[j]);
    }
    uint64_t s = 0x2468aceULL + (uint64_t)hetero;
    enum { DRAWS = 100 };
    size_t inside = 0, total = 0;
    *zmax = 0;
    for (int d = 0; d < DRAWS; d++) {
        for (size_t i = 0; i < MF; i++)
            for (int j = 0; j < MT; j++)
                mc->target[i * MT + j] = clean[i * MT + j] + sd[j] * gauss(&s);
        mc->target[17 * MT + 1] = NAN; /* a missing sample */
        sim_calibrate_report rep;
        assert_int_equal(sim_calibrate_fit_moments(&mc->base, mc->q, mc->qd, MF, mc->tg, MT, mc->target,
                                         &mc->sw, 1, mc->par, 8, hetero ? w : NULL, &OPTS, &rep,
                                         NULL, NULL, NULL),
                         SIM_CALIBRATE_OK);
        assert_int_equal(rep.dof, MF * MT - 1 - 8);
        if (hetero) assert_true(fabs(rep.sigma - 1.0) < 0.1); /* weights 1 / variance */
        for (int j = 0; j < 8; j++) {
            const double z = fabs(rep.value[j] - mc->truth[j]) / rep.se[j];
            *zmax = fmax(*zmax, z);
            inside += z <= 1.0;
            total++;
            assert_false(rep.at_bound[j]);
        }
    }
    memcpy(mc->target, clean, MF * MT * sizeof *clean);
    free(clean);
    return (double)inside / (double)total;
}

static void test_moments_coverage(void **state)
{
    (void)state;
    moment_case *mc = malloc(sizeof *mc);
    moment_case_init(mc);
    for (int hetero = 0; hetero < 2; hetero++) {
        double zmax;
        const double frac = coverage(mc, hetero, &zmax);
        print_message("%s: coverage of +-1 se %.3f over 800 estimates, max |z| %.2f\n",
                      hetero ? "per-target noise, weighted" : "common noise", frac, zmax);
        /* binomial sd of the fraction: sqrt(0.683 * 0.317 / 800) = 0.016 */
        assert_true(frac > 0.60 && frac < 0.77);
        assert_true(zmax < 5.0);
    }
    free(mc);
}

/* ---- motion ---------------------------------------------------------------------- */

enum { NF = 61 };

typedef struct {
    dyn_model start, truth_model;
    sim_simulate_config cfg;
    unsigned char fr[13], lk[13];
    double t[NF], q[NF * 13], qd0[13];
    sim_simulate_switch sw[2];
    sim_calibrate_param par[4];
    double truth[4];
} motion_case;

static void motion_case_init(motion_case *mc)
{
    memset(mc, 0, sizeof *mc);
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 1);
    const dyn_muscle_law zero = {0};
    for (int i = 0; i < DYN_MODEL_ARM_NMUSCLE; i++) p.muscle[i].law = zero;
    dyn_muscle_law bic = zero, tri = zero, bic2 = zero, tri2 = zero;
    bic.k1 = 4413.0;
    bic.mu = 2500.0;
    tri.k1 = 810.0;
    tri.e1 = 0.26;
    bic2.k1 = 2900.0;
    bic2.mu = 3900.0;
    tri2.k1 = 4100.0;
    tri2.e1 = 0.26;
    tri2.mu = 5200.0;
    p.muscle[DYN_MODEL_ARM_BICEPS].law = bic;
    p.muscle[DYN_MODEL_ARM_TRICEPS].law = tri;
    assert_int_equal(dyn_model_arm_build(&p, &mc->truth_model), DYN_MODEL_OK);
    mc->truth_model.nmuscle = 2;
    mc->fr[DYN_MODEL_ARM_ELBOW_FLEX] = 1;
    memset(mc->lk, 1, sizeof mc->lk);
    mc->lk[DYN_MODEL_ARM_ELBOW_FLEX] = 0;
    mc->cfg.free_mask = mc->fr;
    mc->cfg.locked_mask = mc->lk;
    mc->cfg.load_body = DYN_MODEL_ARM_BALL;
    mc->cfg.load_mass = 10 * LB;
    mc->cfg.qdot0 = mc->qd0;
    /* Cash-Karp: fewer stages than rk8pd per frame interval, which at 30 Hz is about one
     * step; the fit runs hundreds of simulations. */
    mc->cfg.ode = (dyn_forward_opts){DYN_FORWARD_RKCK, 1e-3, 1e-10, 1e-10, 0};
    mc->cfg.switch_tol = 1e-10;
    mc->sw[0] = (sim_simulate_switch){DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_ELBOW_FLEX, 2.3, 1, bic2};
    mc->sw[1] = (sim_simulate_switch){DYN_MODEL_ARM_TRICEPS, DYN_MODEL_ARM_ELBOW_FLEX, 2.3, 1, tri2};
    mc->cfg.switches = mc->sw;
    mc->cfg.nswitch = 2;
    const double q0[13] = {0.113, -0.247, 1.021, 0, 0, -1.37, 0, 0, 0.61, 0.55, 0, 0, 0.4};
    for (size_t i = 0; i < NF; i++) {
        mc->t[i] = i / 30.0;
        memcpy(mc->q + i * 13, q0, sizeof q0);
    }
    double *qs = malloc(NF * 13 * sizeof *qs);
    sim_simulate_report rep;
    assert_int_equal(sim_simulate_run(&mc->truth_model, &mc->cfg, mc->t, NF, mc->q, qs, NULL, &rep), SIM_SIMULATE_OK);
    assert_false(isnan(rep.switch_time[0])); /* the switched phase is in the data */
    memcpy(mc->q, qs, NF * 13 * sizeof *qs);
    free(qs);
    /* The fit starts from other constants, near enough for the motion to keep its
     * character (the elbow rising past the switch): far away, the swing that falls
     * instead of rising is a different local minimum. */
    p.muscle[DYN_MODEL_ARM_BICEPS].law.k1 = 4700;
    p.muscle[DYN_MODEL_ARM_BICEPS].law.mu = 1900;
    p.muscle[DYN_MODEL_ARM_TRICEPS].law.k1 = 1000;
    assert_int_equal(dyn_model_arm_build(&p, &mc->start), DYN_MODEL_OK);
    mc->start.nmuscle = 2; /* the other three carry no force: leave them out, for speed */
    mc->sw[0].law.k1 = 2500;
    const sim_calibrate_param par[4] = {
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_K1, -1, 1000, 10000, 4700},
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_MU, -1, 0, 10000, 1900},
        {DYN_MODEL_ARM_TRICEPS, SIM_CALIBRATE_K1, -1, 0, 5000, 1000},
        {DYN_MODEL_ARM_BICEPS, SIM_CALIBRATE_K1, 0, 100, 10000, 2500},
    };
    memcpy(mc->par, par, sizeof par);
    const double truth[4] = {4413, 2500, 810, 2900};
    memcpy(mc->truth, truth, sizeof truth);
}

static void test_motion_exact(void **state)
{
    (void)state;
    motion_case *mc = malloc(sizeof *mc);
    motion_case_init(mc);
    sim_calibrate_report rep;
    dyn_model fitted;
    sim_simulate_switch fsw[2];
    const int rc = sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, NULL, &MOTION_OPTS,
                                  &rep, &fitted, fsw, NULL);
    print_message("motion fit: %s, %zu iterations, %zu evaluations, rms %.2e rad\n",
                  sim_calibrate_strerror(rc), rep.iterations, rep.nfev, rep.rms);
    assert_int_equal(rc, SIM_CALIBRATE_OK);
    for (int j = 0; j < 4; j++) {
        print_message("param %d: %.6f (true %.0f)\n", j, rep.value[j], mc->truth[j]);
        assert_true(fabs(rep.value[j] - mc->truth[j]) <= 0.01 * mc->truth[j]);
    }
    assert_true(fsw[0].law.k1 == rep.value[3]);
    assert_true(fsw[1].law.k1 == mc->sw[1].law.k1); /* not fitted: as given */
    assert_true(fitted.muscle[DYN_MODEL_ARM_TRICEPS].law.k1 == rep.value[2]);
    free(mc);
}

static void test_motion_noise(void **state)
{
    (void)state;
    motion_case *mc = malloc(sizeof *mc);
    motion_case_init(mc);
    uint64_t s = 0x13579bdfULL;
    for (size_t i = 1; i < NF; i++) mc->q[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX] += 0.01 * gauss(&s);
    sim_calibrate_report rep;
    dyn_model fitted;
    sim_simulate_switch fsw[2];
    double res[NF - 1];
    /* Weights 1 / variance: the weighted residual scale is then 1, the unweighted one the
     * noise's 0.01 rad. */
    double wc[13];
    for (int k = 0; k < 13; k++) wc[k] = 1.0 / (0.01 * 0.01);
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, wc, &MOTION_OPTS,
                                    &rep, &fitted, fsw, res),
                     SIM_CALIBRATE_OK);
    /* The residuals are those of a simulation with the fitted set. */
    sim_simulate_config c = mc->cfg;
    c.switches = fsw;
    double *qs = malloc(NF * 13 * sizeof *qs);
    sim_simulate_report srep;
    assert_int_equal(sim_simulate_run(&fitted, &c, mc->t, NF, mc->q, qs, NULL, &srep), SIM_SIMULATE_OK);
    double ss = 0;
    for (size_t i = 1; i < NF; i++) {
        const size_t k = i * 13 + DYN_MODEL_ARM_ELBOW_FLEX;
        assert_close(res[i - 1], qs[k] - mc->q[k], 1e-12);
        ss += res[i - 1] * res[i - 1];
    }
    assert_close(rep.rms, sqrt(ss / (NF - 1)), 1e-12);
    assert_close(rep.sigma, sqrt(ss * wc[0] / (NF - 1 - 4)), 1e-10);
    free(qs);
    /* the residual scale is the noise's */
    assert_true(rep.rms > 0.008 && rep.rms < 0.012);
    assert_true(rep.sigma > 0.8 && rep.sigma < 1.2);
    for (int j = 0; j < 4; j++) {
        const double z = (rep.value[j] - mc->truth[j]) / rep.se[j];
        print_message("iter %zu nfev %zu param %d: %.3f +- %.3f (true %.0f, z %.2f)\n", rep.iterations, rep.nfev, j, rep.value[j], rep.se[j],
                      mc->truth[j], z);
        assert_true(rep.se[j] > 0);
        assert_true(fabs(z) < 3.0);
    }
    free(mc);
}

static void test_errors(void **state)
{
    (void)state;
    motion_case *mc = malloc(sizeof *mc);
    motion_case_init(mc);
    sim_calibrate_report rep;
    /* no convergence within one iteration: a status, and nothing written */
    sim_calibrate_opts o = MOTION_OPTS;
    o.max_iter = 1;
    dyn_model fitted;
    memset(&fitted, 0xab, sizeof fitted);
    dyn_model before = fitted;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, NULL, &o, &rep,
                                    &fitted, NULL, NULL),
                     SIM_CALIBRATE_ENOCONV);
    assert_false(rep.converged);
    assert_int_equal(rep.iterations, 1);
    assert_memory_equal(&fitted, &before, sizeof fitted);
    assert_false(isnan(rep.value[0])); /* the last iterate, for diagnosis */

    /* options */
    const sim_calibrate_opts bad_opts[] = {{0, 1e-8, 1e-8, 1e-8, 1e-5},   {10, 0, 1e-8, 1e-8, 1e-5},
                                 {10, 1e-8, NAN, 1e-8, 1e-5},   {10, 1e-8, 1e-8, -1, 1e-5},
                                 {10, 1e-8, 1e-8, 1e-8, 0}};
    for (size_t i = 0; i < 5; i++)
        assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, NULL,
                                        &bad_opts[i], &rep, NULL, NULL, NULL),
                         SIM_CALIBRATE_EINVAL);
    assert_int_equal(sim_calibrate_fit_motion(NULL, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, NULL, &OPTS,
                                    NULL, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    dyn_model bad = mc->start;
    bad.body[1].mass = -1;
    assert_int_equal(sim_calibrate_fit_motion(&bad, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);

    /* parameters */
    sim_calibrate_param p[4];
    memcpy(p, mc->par, sizeof p);
    p[0].muscle = 7;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    memcpy(p, mc->par, sizeof p);
    p[1].field = 3;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    memcpy(p, mc->par, sizeof p);
    p[3].phase = 2; /* only two switches */
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    p[3].phase = 1; /* switch 1 is the triceps' */
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    p[3].phase = -2;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    memcpy(p, mc->par, sizeof p);
    p[2] = p[0]; /* repeated */
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 0, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, NULL, 2, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par,
                                    SIM_CALIBRATE_MAX_PARAMS + 1, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    const double bounds[][3] = {{5, 5, 5}, {6, 5, 5.5}, {-1, 5, 2}, {0, INFINITY, 2},
                                {0, 5, 0}, {0, 5, 5},   {0, 5, NAN}};
    for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; i++) {
        memcpy(p, mc->par, sizeof p);
        p[1].lower = bounds[i][0];
        p[1].upper = bounds[i][1];
        p[1].initial = bounds[i][2];
        assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, p, 4, NULL, &OPTS,
                                        &rep, NULL, NULL, NULL),
                         SIM_CALIBRATE_EBOUNDS);
    }
    sim_simulate_config c = mc->cfg;
    c.nswitch = SIM_SIMULATE_MAX_SWITCHES + 1;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &c, mc->t, NF, mc->q, mc->par, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    /* the simulation fails: at the start, and for a candidate */
    c = mc->cfg;
    c.ode.max_steps = 1;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &c, mc->t, NF, mc->q, mc->par, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_ESIM);
    assert_int_equal(rep.sim_simulate_status, SIM_SIMULATE_EDIVERGE);
    /* A speed limit at the starting constants' peak speed: the first Jacobian
     * evaluation's step up in the biceps stiffness runs faster and fails, a status. */
    double *qs = malloc(NF * 13 * sizeof *qs), *qds = malloc(NF * 13 * sizeof *qds);
    double vstart = 0;
    sim_simulate_report srep;
    c = mc->cfg;
    assert_int_equal(sim_simulate_run(&mc->start, &c, mc->t, NF, mc->q, qs, qds, &srep), SIM_SIMULATE_OK);
    for (size_t i = 0; i < NF; i++) vstart = fmax(vstart, fabs(qds[i * 13 + DYN_MODEL_ARM_ELBOW_FLEX]));
    c.max_speed = vstart * (1 + 1e-9);
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &c, mc->t, NF, mc->q, mc->par, 4, NULL, &MOTION_OPTS,
                                    &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_ESIM);
    assert_int_equal(rep.sim_simulate_status, SIM_SIMULATE_EDIVERGE);
    free(qs);
    free(qds);
    c = mc->cfg;
    c.free_mask = NULL;
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &c, mc->t, NF, mc->q, mc->par, 4, NULL, &OPTS, &rep,
                                    NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    double wc[13];
    for (int k = 0; k < 13; k++) wc[k] = k == DYN_MODEL_ARM_ELBOW_FLEX ? -1.0 : NAN; /* only free */
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, NF, mc->q, mc->par, 4, wc,
                                    &MOTION_OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    /* too few residuals: 4 frames, one free coordinate, 4 parameters */
    assert_int_equal(sim_calibrate_fit_motion(&mc->start, &mc->cfg, mc->t, 4, mc->q, mc->par, 4, NULL, &OPTS,
                                    &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EDOF);
    free(mc);

    /* moments */
    moment_case *m = malloc(sizeof *m);
    moment_case_init(m);
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_OK);
    sim_calibrate_target tg[MT];
    memcpy(tg, m->tg, sizeof tg);
    tg[1].muscle = 5;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_ETARGET);
    tg[1] = m->tg[1];
    tg[2].coord = 13;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_ETARGET);
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, NULL, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    sim_simulate_switch sw = m->sw;
    sw.law.k1 = -3;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    sw = m->sw;
    sw.coord = 14;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    /* a phase parameter without its switch */
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, NULL, 0,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EPARAM);
    m->q[40] = NAN;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    m->q[40] = 0.1;
    m->target[5] = INFINITY;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    const double wbad[MT] = {1.0, 0.0, 2.0};
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, wbad, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    /* all targets missing: no degrees of freedom */
    for (size_t i = 0; i < MF * MT; i++) m->target[i] = NAN;
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EDOF);
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, 0, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    assert_int_equal(sim_calibrate_fit_moments(&m->base, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &bad_opts[0], &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    dyn_model bm = m->base;
    bm.body[2].mass = -1;
    assert_int_equal(sim_calibrate_fit_moments(&bm, m->q, m->qd, MF, m->tg, MT, m->target, &m->sw, 1,
                                     m->par, 8, NULL, &OPTS, &rep, NULL, NULL, NULL),
                     SIM_CALIBRATE_EINVAL);
    free(m);

    for (int k = 0; k < SIM_CALIBRATE_NSTATUS; k++) assert_true(strlen(sim_calibrate_strerror(k)) > 0);
    assert_string_equal(sim_calibrate_strerror(SIM_CALIBRATE_NSTATUS), "calibrate: unknown status");
    assert_string_equal(sim_calibrate_strerror(-1), "calibrate: unknown status");
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_moments_exact), cmocka_unit_test(test_moments_coverage),
        cmocka_unit_test(test_motion_exact),  cmocka_unit_test(test_motion_noise),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
