/* test_whatif.c - the what-if language and its application (src/sim/whatif.c, MODEL.md 10):
 * every form of the grammar and every error with its position; body mass x 1.1 scales
 * every net moment by 1.1 (no muscles); a muscle's stiffness change moves only the moments
 * that muscle spans; the changed q, qdot, qddot checked against each other by numerical
 * differentiation; the window's integral; the peak table and its names. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/lagrange.h"
#include "dyn_fixtures.h"
#include "sim/whatif.h"

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

static const double PI = 3.141592653589793;

static sim_whatif_change parse_ok(const char *s)
{
    sim_whatif_change c;
    size_t pos = 99;
    const int rc = sim_whatif_parse(s, &c, &pos);
    if (rc != SIM_WHATIF_OK) {
        print_error("'%s': %s at %zu\n", s, sim_whatif_strerror(rc), pos);
        fail();
    }
    return c;
}

static void parse_fails(const char *s, int want, size_t want_pos)
{
    sim_whatif_change c;
    memset(&c, 0x5a, sizeof c);
    sim_whatif_change before;
    memcpy(&before, &c, sizeof c); /* bytes, padding included, for the comparison */
    size_t pos = 999;
    const int rc = sim_whatif_parse(s, &c, &pos);
    if (rc != want || pos != want_pos) {
        print_error("'%s': got %d at %zu, want %d at %zu\n", s, rc, pos, want, want_pos);
        fail();
    }
    assert_memory_equal(&c, &before, sizeof c);
}

static void test_parse(void **state)
{
    (void)state;
    sim_whatif_change c = parse_ok("trunk_lean+=10deg");
    assert_int_equal(c.target, SIM_WHATIF_ANGLE);
    assert_int_equal(c.op, SIM_WHATIF_ADD);
    assert_int_equal(c.coord, DYN_MODEL_ARM_TRUNK_LEAN);
    assert_close(c.value, 10 * PI / 180, 1e-16);
    c = parse_ok("  gh_abduction -= 15 deg ");
    assert_int_equal(c.op, SIM_WHATIF_SUB);
    assert_int_equal(c.coord, DYN_MODEL_ARM_GH_ABD);
    assert_close(c.value, 15 * PI / 180, 1e-16);
    c = parse_ok("elbow_flexion=1.25rad");
    assert_int_equal(c.op, SIM_WHATIF_SET);
    assert_close(c.value, 1.25, 0);
    c = parse_ok("wrist_pronation*=1.5");
    assert_int_equal(c.op, SIM_WHATIF_MUL);
    assert_int_equal(c.coord, DYN_MODEL_ARM_PRONATION);
    assert_close(c.value, 1.5, 0);
    c = parse_ok("gh_rotation_velocity+=500dps");
    assert_int_equal(c.target, SIM_WHATIF_VELOCITY);
    assert_int_equal(c.coord, DYN_MODEL_ARM_GH_AXIAL);
    assert_close(c.value, 500 * PI / 180, 1e-13);
    c = parse_ok("trunk_rotation_velocity-=2.5e1rad/s");
    assert_int_equal(c.coord, DYN_MODEL_ARM_TRUNK_ROT);
    assert_int_equal(c.op, SIM_WHATIF_SUB);
    assert_close(c.value, 25, 0);
    c = parse_ok("wrist_ulnar_deviation_velocity+=.5deg/s");
    assert_int_equal(c.coord, DYN_MODEL_ARM_WRIST_DEV);
    assert_close(c.value, 0.5 * PI / 180, 1e-16);
    c = parse_ok("body_mass+=10kg");
    assert_int_equal(c.target, SIM_WHATIF_BODY_MASS);
    assert_close(c.value, 10, 0);
    c = parse_ok("body_mass-=22lb");
    assert_close(c.value, 22 * 0.45359237, 1e-13);
    c = parse_ok("body_mass*=1.1");
    assert_close(c.value, 1.1, 0);
    c = parse_ok("infraspinatus.stiffness*=2");
    assert_int_equal(c.target, SIM_WHATIF_MUSCLE);
    assert_int_equal(c.muscle, DYN_MODEL_ARM_INFRASPINATUS);
    assert_int_equal(c.prop, SIM_WHATIF_STIFFNESS);
    c = parse_ok("deltoid.damping*=0.5");
    assert_int_equal(c.prop, SIM_WHATIF_DAMPING);
    c = parse_ok("triceps.damping=310Ns/m");
    assert_close(c.value, 310, 0);
    c = parse_ok("pectoralis_major.rest_length+=2cm");
    assert_int_equal(c.muscle, DYN_MODEL_ARM_PEC_MAJOR);
    assert_int_equal(c.prop, SIM_WHATIF_REST_LENGTH);
    assert_close(c.value, 0.02, 1e-17);
    c = parse_ok("biceps.rest_length-=15mm");
    assert_close(c.value, 0.015, 1e-17);
    c = parse_ok("trunk_tilt+=-7.5deg");
    assert_close(c.value, -7.5 * PI / 180, 1e-16);
    for (size_t k = DYN_MODEL_ARM_TRUNK_TILT; k < DYN_MODEL_ARM_NCOORD; k++) {
        char buf[64];
        snprintf(buf, sizeof buf, "%s+=1rad", sim_whatif_coord_name(k));
        assert_int_equal(parse_ok(buf).coord, k);
    }

    /* errors and where they are */
    parse_fails("", SIM_WHATIF_ESYNTAX, 0);
    parse_fails("   +=1deg", SIM_WHATIF_ESYNTAX, 3);
    parse_fails("trunk_leen+=10deg", SIM_WHATIF_ENAME, 0);
    parse_fails("trunk_x+=1m", SIM_WHATIF_ENAME, 0);
    parse_fails("gh_rotation_speed+=1dps", SIM_WHATIF_ENAME, 0);
    parse_fails("supraspinatus.stiffness*=2", SIM_WHATIF_ENAME, 0);
    parse_fails("biceps.bulk*=2", SIM_WHATIF_ENAME, 7);
    parse_fails("trunk_lean%=10deg", SIM_WHATIF_ESYNTAX, 10);
    parse_fails("trunk_lean 10deg", SIM_WHATIF_ESYNTAX, 11);
    parse_fails("trunk_lean+=", SIM_WHATIF_ESYNTAX, 12);
    parse_fails("trunk_lean+=abc", SIM_WHATIF_ESYNTAX, 12);
    parse_fails("trunk_lean+=inf deg", SIM_WHATIF_ESYNTAX, 12);
    parse_fails("trunk_lean+=0x10deg", SIM_WHATIF_EUNIT, 13);
    parse_fails("trunk_lean+=1e999deg", SIM_WHATIF_ESYNTAX, 12);
    parse_fails("trunk_lean+=10", SIM_WHATIF_EUNIT, 14);
    parse_fails("trunk_lean+=10kg", SIM_WHATIF_EUNIT, 14);
    parse_fails("trunk_lean+=10 deg extra", SIM_WHATIF_ESYNTAX, 19);
    parse_fails("trunk_lean*=2deg", SIM_WHATIF_EUNIT, 13);
    parse_fails("trunk_lean*=-2", SIM_WHATIF_EVALUE, 12);
    parse_fails("gh_rotation_velocity+=500deg", SIM_WHATIF_EUNIT, 25);
    parse_fails("gh_rotation_velocity*=2", SIM_WHATIF_EOP, 20);
    parse_fails("gh_rotation_velocity=2rad/s", SIM_WHATIF_EOP, 20);
    parse_fails("infraspinatus.stiffness+=2", SIM_WHATIF_EOP, 23);
    parse_fails("deltoid.rest_length+=2", SIM_WHATIF_EUNIT, 22);
    parse_fails("deltoid.damping+=2N/m", SIM_WHATIF_EUNIT, 18);
    parse_fails("body_mass+=10", SIM_WHATIF_EUNIT, 13);
    parse_fails("body_mass+=10cm", SIM_WHATIF_EUNIT, 13);
    sim_whatif_change cc;
    size_t pos;
    assert_int_equal(sim_whatif_parse(NULL, &cc, &pos), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_parse("body_mass*=2", NULL, &pos), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_parse("body_mass*=2", &cc, NULL), SIM_WHATIF_OK);
    assert_null(sim_whatif_coord_name(DYN_MODEL_ARM_NCOORD));
    assert_string_equal(sim_whatif_coord_name(DYN_MODEL_ARM_GH_HABD), "gh_horizontal_abduction");

    for (int k = 0; k < SIM_WHATIF_NSTATUS; k++) assert_true(strlen(sim_whatif_strerror(k)) > 0);
    assert_string_equal(sim_whatif_strerror(SIM_WHATIF_NSTATUS), "whatif: unknown status");
    assert_string_equal(sim_whatif_strerror(-1), "whatif: unknown status");
}

/* Body mass x 1.1, no muscles: every net moment x 1.1 at any state. */
static void test_body_mass(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 0), p2 = p;
    assert_int_equal(sim_whatif_apply_param(&(sim_whatif_change){.target = SIM_WHATIF_BODY_MASS,
                                                          .op = SIM_WHATIF_MUL, .value = 1.1},
                                        &p2),
                     SIM_WHATIF_OK);
    sim_whatif_change c = parse_ok("body_mass*=1.1");
    dyn_model_arm_param p3;
    memcpy(&p3, &p, sizeof p);
    assert_int_equal(sim_whatif_apply_param(&c, &p3), SIM_WHATIF_OK);
    assert_true(p2.body_mass == p3.body_mass);
    assert_close(p3.body_mass, 83.7 * 1.1, 1e-13);
    dyn_model m1, m2;
    assert_int_equal(dyn_model_arm_build(&p, &m1), DYN_MODEL_OK);
    assert_int_equal(dyn_model_arm_build(&p3, &m2), DYN_MODEL_OK);
    uint64_t s = 0x1234567ULL;
    double worst = 0;
    for (int f = 0; f < 200; f++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        dyn_lagrange_result a, b;
        assert_int_equal(dyn_lagrange_inverse(&m1, q, qd, qdd, &a), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse(&m2, q, qd, qdd, &b), DYN_LAGRANGE_OK);
        /* Exact in real arithmetic; in floating point each moment is a sum of terms that
         * each scale by 1.1, so the rounding is relative to the frame's largest moment. */
        double scale = 0;
        for (int k = 0; k < 13; k++) scale = fmax(scale, fabs(a.net[k]));
        for (int k = 0; k < 13; k++) {
            const double rel = fabs(b.net[k] - 1.1 * a.net[k]) / scale;
            worst = fmax(worst, rel);
            assert_true(rel <= 1e-14);
        }
    }
    print_message("body mass x 1.1: worst departure from 1.1 x net, relative to the frame's "
                  "largest: %.2e\n", worst);

    /* +10 kg: factor (m + 10) / m. */
    dyn_model_arm_param p4;
    memcpy(&p4, &p, sizeof p);
    assert_int_equal(sim_whatif_apply_param(&(sim_whatif_change){.target = SIM_WHATIF_BODY_MASS,
                                                          .op = SIM_WHATIF_ADD, .value = 10.0},
                                        &p4),
                     SIM_WHATIF_OK);
    assert_close(p4.body_mass, 93.7, 1e-13);
    c = parse_ok("body_mass-=100kg");
    memcpy(&p4, &p, sizeof p);
    assert_int_equal(sim_whatif_apply_param(&c, &p4), SIM_WHATIF_EVALUE);
    assert_memory_equal(&p4, &p, sizeof p);
    c = parse_ok("body_mass=71.2kg");
    assert_int_equal(sim_whatif_apply_param(&c, &p4), SIM_WHATIF_OK);
    assert_close(p4.body_mass, 71.2, 0);
    /* an angle change leaves the parameters alone */
    memcpy(&p4, &p, sizeof p);
    c = parse_ok("trunk_lean+=10deg");
    assert_int_equal(sim_whatif_apply_param(&c, &p4), SIM_WHATIF_OK);
    assert_memory_equal(&p4, &p, sizeof p);
    assert_int_equal(sim_whatif_apply_param(NULL, &p4), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_apply_param(&c, NULL), SIM_WHATIF_EINVAL);
    c.value = NAN;
    assert_int_equal(sim_whatif_apply_param(&c, &p4), SIM_WHATIF_EINVAL);
    c = parse_ok("body_mass*=2");
    c.value = -2; /* built by hand: the parser refuses it */
    assert_int_equal(sim_whatif_apply_param(&c, &p4), SIM_WHATIF_EVALUE);
    c.target = 17;
    c.value = 2;
    assert_int_equal(sim_whatif_apply_param(&c, &p4), SIM_WHATIF_EINVAL);
}

static void test_muscle_changes(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 1);
    dyn_model m1;
    assert_int_equal(dyn_model_arm_build(&p, &m1), DYN_MODEL_OK);
    const char *texts[] = {"infraspinatus.stiffness*=2", "biceps.damping*=0.5",
                           "deltoid.rest_length+=2cm", "triceps.rest_length-=2cm",
                           "pectoralis_major.stiffness*=0.5"};
    const size_t which[] = {DYN_MODEL_ARM_INFRASPINATUS, DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_DELTOID,
                            DYN_MODEL_ARM_TRICEPS, DYN_MODEL_ARM_PEC_MAJOR};
    for (size_t t = 0; t < 5; t++) {
        sim_whatif_change c = parse_ok(texts[t]);
        dyn_model_arm_param p2;
        memcpy(&p2, &p, sizeof p);
        assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_OK);
        const dyn_muscle_law *a = &p.muscle[which[t]].law, *b = &p2.muscle[which[t]].law;
        switch (t) {
        case 0: case 4:
            assert_close(b->k1, a->k1 * c.value, 0);
            assert_close(b->k2, a->k2 * c.value, 0);
            break;
        case 1: assert_close(b->mu, 0.5 * a->mu, 0); break;
        case 2:
            assert_close(b->e1, a->e1 + 0.02, 1e-16);
            assert_close(b->e2, a->e2 + 0.02, 1e-16);
            break;
        default: assert_close(b->e1, a->e1 - 0.02, 1e-16); break;
        }
        for (size_t j = 0; j < DYN_MODEL_ARM_NMUSCLE; j++)
            if (j != which[t])
                assert_memory_equal(&p.muscle[j], &p2.muscle[j], sizeof p.muscle[j]);
        dyn_model m2;
        assert_int_equal(dyn_model_arm_build(&p2, &m2), DYN_MODEL_OK);
        unsigned char spans[DYN_MODEL_MAX_COORDS];
        assert_int_equal(dyn_model_muscle_spans(&m1, which[t], spans), DYN_MODEL_OK);
        uint64_t s = 0xbeef00ULL + t;
        int moved = 0;
        for (int f = 0; f < 60; f++) {
            double q[13], qd[13], qdd[13];
            fx_state(&s, 13, q, qd, qdd);
            for (int k = 0; k < 13; k++) qd[k] *= 0.1; /* keep the Hill factor off its floor */
            dyn_lagrange_result ra, rb;
            assert_int_equal(dyn_lagrange_inverse(&m1, q, qd, qdd, &ra), DYN_LAGRANGE_OK);
            assert_int_equal(dyn_lagrange_inverse(&m2, q, qd, qdd, &rb), DYN_LAGRANGE_OK);
            for (int k = 0; k < 13; k++) {
                assert_true(ra.net[k] == rb.net[k]);
                for (size_t j = 0; j < DYN_MODEL_ARM_NMUSCLE; j++)
                    if (j != which[t]) assert_true(ra.muscle_q[j][k] == rb.muscle_q[j][k]);
                if (!spans[k]) {
                    assert_true(ra.drive[k] == rb.drive[k]);
                    assert_true(rb.muscle_q[which[t]][k] == 0.0);
                } else if (ra.drive[k] != rb.drive[k]) {
                    moved = 1;
                }
            }
        }
        assert_true(moved);
    }
    sim_whatif_change c = parse_ok("biceps.rest_length-=1m");
    dyn_model_arm_param p2;
    memcpy(&p2, &p, sizeof p);
    assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_EVALUE);
    c = parse_ok("biceps.damping-=1e9Ns/m");
    assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_EVALUE);
    assert_memory_equal(&p2, &p, sizeof p);
    c = parse_ok("biceps.stiffness*=2");
    c.op = SIM_WHATIF_ADD; /* by hand: the parser refuses it */
    assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_EINVAL);
    c.op = SIM_WHATIF_MUL;
    c.muscle = 9;
    assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_EINVAL);
    c.muscle = 0;
    c.prop = 5;
    assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_EINVAL);
}

/* Base motion: q_k = a_k sin(w_k t + f_k) with its exact derivatives. */
static void base_motion(size_t n, const double *t, size_t nf, double *q, double *qd, double *qdd)
{
    for (size_t i = 0; i < nf; i++)
        for (size_t k = 0; k < n; k++) {
            const double a = 0.3 + 0.05 * k, w = 4.0 + 1.3 * k, f = 0.2 * k;
            q[i * n + k] = a * sin(w * t[i] + f) + 0.1 * k;
            qd[i * n + k] = a * w * cos(w * t[i] + f);
            qdd[i * n + k] = -a * w * w * sin(w * t[i] + f);
        }
}

/* Numerical differentiation of the changed trajectory on 3-sample stencils across the
 * window, ramps included.  With h = 3e-6 s, ramps of 0.08 s (smoothstep derivatives up to
 * 60 / ramp^3 and 360 / ramp^4) and changes up to 2 rad or 8.7 rad/s, the truncation
 * errors h^2/6 |q'''| and h^2/6 |q''''| stay below 1e-7 rad/s and 3e-5 rad/s^2; rounding
 * adds about 1e-9.  A missing term (w' Delta, say) would be off by ~1 rad/s. */
static void test_motion_consistency(void **state)
{
    (void)state;
    sim_whatif_window w;
    assert_int_equal(sim_whatif_window_cycle(0.21, 0.37, 0.08, &w), SIM_WHATIF_OK);
    const char *texts[] = {"gh_abduction+=10deg", "trunk_lean-=12.5deg", "elbow_flexion*=1.3",
                           "wrist_flexion=0.4rad", "gh_rotation_velocity+=500dps",
                           "trunk_rotation_velocity-=90dps"};
    const double h = 3e-6;
    enum { N = 13 };
    for (size_t c = 0; c < 6; c++) {
        sim_whatif_change ch = parse_ok(texts[c]);
        double worst_v = 0, worst_a = 0;
        for (double tc = 0.05; tc < 0.55; tc += 0.00731) {
            const double t[3] = {tc - h, tc, tc + h};
            double q[3 * N], qd[3 * N], qdd[3 * N], q0[3 * N], qd0[3 * N], qdd0[3 * N];
            base_motion(N, t, 3, q, qd, qdd);
            memcpy(q0, q, sizeof q);
            memcpy(qd0, qd, sizeof qd);
            memcpy(qdd0, qdd, sizeof qdd);
            assert_int_equal(sim_whatif_apply_motion(&ch, &w, t, 3, N, q, qd, qdd), SIM_WHATIF_OK);
            const size_t k = ch.coord;
            const double v_num = (q[2 * N + k] - q[k]) / (2 * h);
            const double a_num = (qd[2 * N + k] - qd[k]) / (2 * h);
            worst_v = fmax(worst_v, fabs(v_num - qd[N + k]));
            worst_a = fmax(worst_a, fabs(a_num - qdd[N + k]));
            /* other coordinates untouched */
            for (size_t j = 0; j < 3 * N; j++)
                if (j % N != k) {
                    assert_true(q[j] == q0[j] && qd[j] == qd0[j] && qdd[j] == qdd0[j]);
                }
            /* the full change inside the cycle, none before the rise */
            const double dq = q[N + k] - q0[N + k], dv = qd[N + k] - qd0[N + k];
            if (tc >= 0.21 && tc <= 0.37) {
                switch (c) {
                case 0: assert_close(dq, 10 * PI / 180, 1e-15); break;
                case 1: assert_close(dq, -12.5 * PI / 180, 1e-15); break;
                case 2: assert_close(q[N + k], 1.3 * q0[N + k], 1e-15); break;
                case 3: assert_close(q[N + k], 0.4, 1e-15); break;
                case 4: assert_close(dv, 500 * PI / 180, 1e-12); break;
                default: assert_close(dv, -90 * PI / 180, 1e-12); break;
                }
            }
            if (tc + h <= 0.13) {
                assert_true(dq == 0.0 && dv == 0.0);
            }
            if (tc - h >= 0.45 && c < 4) {
                assert_true(dq == 0.0 && dv == 0.0);
            }
            /* after the window a velocity bump has moved the angle by its integral:
             * d (ramp/2 + plateau + ramp/2) */
            if (tc - h >= 0.45 && c == 4) assert_close(dq, 500 * PI / 180 * 0.24, 1e-12);
        }
        print_message("%-30s worst |dq/dt - qdot'| %.2e, |dqdot/dt - qddot'| %.2e\n", texts[c],
                      worst_v, worst_a);
        assert_true(worst_v < 1e-6);
        assert_true(worst_a < 1e-4);
    }
}

static void test_window(void **state)
{
    (void)state;
    sim_whatif_window w;
    assert_int_equal(sim_whatif_window_cycle(0.5, 0.8, 0.1, &w), SIM_WHATIF_OK);
    /* The integral against Simpson's rule on a fine grid. */
    double a, b, c, W;
    const size_t n = 20000;
    const double lo = 0.3, hi = 1.0, dx = (hi - lo) / n;
    double simpson = 0;
    for (size_t i = 0; i <= n; i++) {
        assert_int_equal(sim_whatif_window_eval(&w, 0.0, lo + i * dx, &a, NULL, NULL, NULL),
                         SIM_WHATIF_OK);
        simpson += a * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    simpson *= dx / 3;
    assert_int_equal(sim_whatif_window_eval(&w, 0.0, hi, NULL, NULL, NULL, &W), SIM_WHATIF_OK);
    assert_close(W, simpson, 1e-12);
    assert_close(W, 0.05 + 0.3 + 0.05, 1e-15);
    /* w' and w'' by differences, and the smoothstep's symmetry */
    for (double t = 0.35; t < 0.95; t += 0.0037) {
        const double e = 1e-6;
        double ap, am, bp, bm;
        assert_int_equal(sim_whatif_window_eval(&w, 0.0, t, &a, &b, &c, &W), SIM_WHATIF_OK);
        assert_int_equal(sim_whatif_window_eval(&w, 0.0, t + e, &ap, &bp, NULL, NULL), SIM_WHATIF_OK);
        assert_int_equal(sim_whatif_window_eval(&w, 0.0, t - e, &am, &bm, NULL, NULL), SIM_WHATIF_OK);
        assert_close((ap - am) / (2 * e), b, 1e-5);
        assert_close((bp - bm) / (2 * e), c, 1e-2);
        assert_true(a >= 0 && a <= 1);
    }
    assert_int_equal(sim_whatif_window_eval(&w, 0.0, 0.45, &a, NULL, NULL, NULL), SIM_WHATIF_OK);
    assert_close(a, 0.5, 4e-15);
    assert_int_equal(sim_whatif_window_eval(&w, 0.0, 0.85, &a, &b, NULL, NULL), SIM_WHATIF_OK);
    assert_close(a, 0.5, 4e-15);
    assert_close(b, -1.875 / 0.1, 1e-12); /* S'(1/2) = 15/8 */

    /* constant window: the plain shift everywhere, velocity and acceleration unchanged */
    sim_whatif_window k = {1, 0, 0, 0, 0};
    enum { NF = 50, N = 13 };
    double t[NF], q[NF * N], qd[NF * N], qdd[NF * N], q0[NF * N], qd0[NF * N], qdd0[NF * N];
    for (size_t i = 0; i < NF; i++) t[i] = 0.1 + i / 240.0;
    base_motion(N, t, NF, q, qd, qdd);
    memcpy(q0, q, sizeof q);
    memcpy(qd0, qd, sizeof qd);
    memcpy(qdd0, qdd, sizeof qdd);
    sim_whatif_change ch = parse_ok("trunk_lean+=10deg");
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_OK);
    ch = parse_ok("gh_rotation_velocity+=500dps");
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_OK);
    for (size_t i = 0; i < NF; i++) {
        const size_t l = i * N + DYN_MODEL_ARM_TRUNK_LEAN, r = i * N + DYN_MODEL_ARM_GH_AXIAL;
        assert_close(q[l], q0[l] + 10 * PI / 180, 1e-15);
        assert_true(qd[l] == qd0[l] && qdd[l] == qdd0[l]);
        assert_close(qd[r], qd0[r] + 500 * PI / 180, 1e-12);
        assert_close(q[r], q0[r] + 500 * PI / 180 * (t[i] - t[0]), 1e-12);
        assert_true(qdd[r] == qdd0[r]);
    }
    /* parameter changes leave the motion alone */
    ch = parse_ok("body_mass+=10kg");
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_OK);

    /* errors */
    ch = parse_ok("trunk_lean+=10deg");
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, 4, q, qd, qdd), SIM_WHATIF_ECOORD);
    assert_int_equal(sim_whatif_apply_motion(NULL, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, NULL, qdd), SIM_WHATIF_EINVAL);
    double tb[NF];
    memcpy(tb, t, sizeof tb);
    tb[3] = tb[2];
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, tb, NF, N, q, qd, qdd), SIM_WHATIF_EINVAL);
    sim_whatif_window bad = w;
    bad.rise_end = bad.fall_start + 0.01;
    assert_int_equal(sim_whatif_apply_motion(&ch, &bad, t, NF, N, q, qd, qdd), SIM_WHATIF_EWINDOW);
    assert_int_equal(sim_whatif_window_eval(&bad, 0, 0.5, &a, NULL, NULL, NULL), SIM_WHATIF_EWINDOW);
    bad = w;
    bad.rise_start = NAN;
    assert_int_equal(sim_whatif_window_eval(&bad, 0, 0.5, &a, NULL, NULL, NULL), SIM_WHATIF_EWINDOW);
    assert_int_equal(sim_whatif_window_eval(&w, 0, NAN, &a, NULL, NULL, NULL), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_window_eval(NULL, 0, 0.5, &a, NULL, NULL, NULL), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_window_cycle(0.5, 0.4, 0.1, &w), SIM_WHATIF_EWINDOW);
    assert_int_equal(sim_whatif_window_cycle(0.5, 0.8, 0.0, &w), SIM_WHATIF_EWINDOW);
    assert_int_equal(sim_whatif_window_cycle(0.5, 0.8, NAN, &w), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_window_cycle(0.5, 0.8, 0.1, NULL), SIM_WHATIF_EINVAL);
    ch = parse_ok("gh_rotation_velocity+=500dps");
    ch.op = SIM_WHATIF_MUL; /* by hand */
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_EINVAL);
    ch.op = 9;
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_EINVAL);
    ch.op = SIM_WHATIF_ADD;
    ch.target = 9;
    assert_int_equal(sim_whatif_apply_motion(&ch, &k, t, NF, N, q, qd, qdd), SIM_WHATIF_EINVAL);
}

static void test_peaks(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(83.7, 0.0, 1), p2 = p;
    sim_whatif_change c = parse_ok("infraspinatus.stiffness*=2");
    assert_int_equal(sim_whatif_apply_param(&c, &p2), SIM_WHATIF_OK);
    dyn_model m1, m2;
    assert_int_equal(dyn_model_arm_build(&p, &m1), DYN_MODEL_OK);
    assert_int_equal(dyn_model_arm_build(&p2, &m2), DYN_MODEL_OK);
    enum { NF = 40 };
    dyn_lagrange_result *ra = calloc(NF, sizeof *ra), *rb = calloc(NF, sizeof *rb);
    uint64_t s = 0x77ULL;
    for (size_t i = 0; i < NF; i++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        assert_int_equal(dyn_lagrange_inverse(&m1, q, qd, qdd, &ra[i]), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse(&m2, q, qd, qdd, &rb[i]), DYN_LAGRANGE_OK);
    }
    ra[7].net[DYN_MODEL_ARM_ELBOW_FLEX] = NAN; /* skipped */
    size_t want = 13 * 2;
    for (size_t j = 0; j < DYN_MODEL_ARM_NMUSCLE; j++) {
        unsigned char sp[DYN_MODEL_MAX_COORDS];
        assert_int_equal(dyn_model_muscle_spans(&m1, j, sp), DYN_MODEL_OK);
        for (int k = 0; k < 13; k++) want += sp[k];
    }
    sim_whatif_peak rows[128];
    size_t nr = 0;
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 3, NF - 2, rows, 128, &nr), SIM_WHATIF_OK);
    assert_int_equal(nr, want);
    int seen_infra_gh = 0;
    for (size_t r = 0; r < nr; r++) {
        const sim_whatif_peak *pk = &rows[r];
        /* second implementation: max |x| by hand */
        double best = 0;
        size_t bf = 0;
        int any = 0;
        for (size_t i = 3; i < NF - 2; i++) {
            const double x = pk->component == SIM_WHATIF_NET     ? ra[i].net[pk->coord]
                             : pk->component == SIM_WHATIF_DRIVE ? ra[i].drive[pk->coord]
                                                             : ra[i].muscle_q[pk->component][pk->coord];
            if (isnan(x)) continue;
            if (!any || fabs(x) > fabs(best)) best = x, bf = i, any = 1;
        }
        assert_true(pk->baseline == best);
        assert_int_equal(pk->baseline_frame, bf);
        char name[64];
        assert_int_equal(sim_whatif_peak_name(&m1, pk, name, sizeof name), SIM_WHATIF_OK);
        if (!strcmp(name, "gh_rotation_infraspinatus")) {
            seen_infra_gh = 1;
            assert_true(pk->changed != pk->baseline);
        }
        /* only what the infraspinatus spans changes */
        unsigned char sp[DYN_MODEL_MAX_COORDS];
        assert_int_equal(dyn_model_muscle_spans(&m1, DYN_MODEL_ARM_INFRASPINATUS, sp), DYN_MODEL_OK);
        if (!sp[pk->coord] || pk->component == SIM_WHATIF_NET ||
            (pk->component >= 0 && pk->component != DYN_MODEL_ARM_INFRASPINATUS))
            assert_true(pk->changed == pk->baseline || (isnan(pk->changed) && isnan(pk->baseline)) ||
                        (pk->coord == DYN_MODEL_ARM_ELBOW_FLEX && pk->component == SIM_WHATIF_NET));
    }
    assert_true(seen_infra_gh);
    assert_int_equal(rows[0].coord, 0);
    assert_int_equal(rows[0].component, SIM_WHATIF_NET);
    assert_int_equal(rows[1].component, SIM_WHATIF_DRIVE);
    char name[64];
    assert_int_equal(sim_whatif_peak_name(&m1, &rows[0], name, sizeof name), SIM_WHATIF_OK);
    assert_string_equal(name, "trunk_x_net");
    assert_int_equal(sim_whatif_peak_name(&m1, &rows[0], name, 11), SIM_WHATIF_EFULL);
    assert_int_equal(sim_whatif_peak_name(&m1, &rows[0], name, 12), SIM_WHATIF_OK);
    sim_whatif_peak bad = rows[0];
    bad.component = 7;
    assert_int_equal(sim_whatif_peak_name(&m1, &bad, name, sizeof name), SIM_WHATIF_EINVAL);
    bad.component = -3;
    assert_int_equal(sim_whatif_peak_name(&m1, &bad, name, sizeof name), SIM_WHATIF_EINVAL);
    bad = rows[0];
    bad.coord = 13;
    assert_int_equal(sim_whatif_peak_name(&m1, &bad, name, sizeof name), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_peak_name(NULL, &rows[0], name, sizeof name), SIM_WHATIF_EINVAL);

    /* an empty range: NaN peaks at frame nframe; a short table */
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 5, 5, rows, 128, &nr), SIM_WHATIF_OK);
    assert_true(isnan(rows[0].baseline));
    assert_int_equal(rows[0].baseline_frame, NF);
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 0, NF, rows, 10, &nr), SIM_WHATIF_EFULL);
    assert_int_equal(nr, want);
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 0, NF, NULL, 0, &nr), SIM_WHATIF_EFULL);
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 6, 5, rows, 128, &nr), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 0, NF + 1, rows, 128, &nr), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_peaks(NULL, ra, rb, NF, 0, NF, rows, 128, &nr), SIM_WHATIF_EINVAL);
    dyn_model bm = m1;
    bm.body[1].mass = -1;
    assert_int_equal(sim_whatif_peaks(&bm, ra, rb, NF, 0, NF, rows, 128, &nr), SIM_WHATIF_EINVAL);

    /* a model that is not the arm names coordinates q<k> */
    dyn_model pend;
    const double g[3] = {0, 0, -9.81};
    assert_int_equal(dyn_model_init(&pend, 1, g), DYN_MODEL_OK);
    dyn_model_body bd;
    memset(&bd, 0, sizeof bd);
    bd.parent = DYN_MODEL_GROUND;
    bd.nprim = 1;
    bd.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 1, 1.0, 0};
    bd.mass = 1;
    assert_int_equal(dyn_model_add_body(&pend, &bd, NULL), DYN_MODEL_OK);
    sim_whatif_peak pr = {0, SIM_WHATIF_DRIVE, 0, 0, 0, 0};
    assert_int_equal(sim_whatif_peak_name(&pend, &pr, name, sizeof name), SIM_WHATIF_OK);
    assert_string_equal(name, "q0_drive");
    free(ra);
    free(rb);
}

/* A whole what-if from the steps explore.c takes (sim_whatif_apply_param, dyn_model_arm_build, the
 * inverse dynamics of both arms, sim_whatif_peaks): body mass x 1.1 on the rigid arm, whose
 * segment masses and inertias all scale with it, scales every net and drive peak by 1.1 at
 * the same frame. */
static void test_run(void **state)
{
    (void)state;
    enum { NF = 120, N = 13 };
    double t[NF], *q = malloc(NF * N * sizeof *q), *qd = malloc(NF * N * sizeof *qd);
    double *qdd = malloc(NF * N * sizeof *qdd);
    for (size_t i = 0; i < NF; i++) t[i] = i / 240.0;
    base_motion(N, t, NF, q, qd, qdd);
    sim_whatif_peak rows[160];
    size_t nr;
    dyn_model_arm_param rigid = fx_arm(83.7, 0.0, 0), heavier = rigid;
    const sim_whatif_change mass = parse_ok("body_mass*=1.1");
    assert_int_equal(sim_whatif_apply_param(&mass, &heavier), SIM_WHATIF_OK);
    dyn_model m1, m2;
    assert_int_equal(dyn_model_arm_build(&rigid, &m1), DYN_MODEL_OK);
    assert_int_equal(dyn_model_arm_build(&heavier, &m2), DYN_MODEL_OK);
    dyn_lagrange_result *ra = malloc(NF * sizeof *ra), *rb = malloc(NF * sizeof *rb);
    for (size_t i = 0; i < NF; i++) {
        assert_int_equal(dyn_lagrange_inverse(&m1, q + i * N, qd + i * N, qdd + i * N, &ra[i]), DYN_LAGRANGE_OK);
        assert_int_equal(dyn_lagrange_inverse(&m2, q + i * N, qd + i * N, qdd + i * N, &rb[i]), DYN_LAGRANGE_OK);
    }
    assert_int_equal(sim_whatif_peaks(&m1, ra, rb, NF, 10, NF - 10, rows, 160, &nr), SIM_WHATIF_OK);
    assert_int_equal(nr, 26);
    for (size_t r = 0; r < nr; r++) {
        assert_true(rows[r].component == SIM_WHATIF_NET || rows[r].component == SIM_WHATIF_DRIVE);
        assert_close(rows[r].changed, 1.1 * rows[r].baseline, 1e-12 * fabs(rows[r].baseline));
        assert_int_equal(rows[r].changed_frame, rows[r].baseline_frame);
    }
    assert_int_equal(m1.nmuscle, 0);
    free(q);
    free(qd);
    free(qdd);
    free(ra);
    free(rb);
}

/* The range check over a 4 x 2 trajectory written out by hand: coordinate 1 holds
 * 0.5, 1.5, -0.2, 1.1 with the range [0, 1]: frame 1 is 0.5 beyond, frame 2 0.2, frame 3
 * 0.1, so frame 1 is reported; masking frame 1 leaves frame 2; a NaN beats any finite
 * excess; coordinate 0 (all inside) passes. */
static void test_check_range(void **state)
{
    (void)state;
    double q[8] = {0.1, 0.5, 0.2, 1.5, 0.3, -0.2, 0.4, 1.1};
    size_t f = 99;
    double v = 0;
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 0, 0, 1, &f, &v), SIM_WHATIF_OK);
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 1, 0, 1, &f, &v), SIM_WHATIF_EVALUE);
    assert_int_equal(f, 1);
    assert_true(v == 1.5);
    const unsigned char mask[4] = {1, 0, 1, 1};
    assert_int_equal(sim_whatif_check_range(q, mask, 4, 2, 1, 0, 1, &f, &v), SIM_WHATIF_EVALUE);
    assert_int_equal(f, 2);
    assert_true(v == -0.2);
    q[7] = NAN;
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 1, 0, 1, &f, &v), SIM_WHATIF_EVALUE);
    assert_int_equal(f, 3);
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 1, -10, 10, NULL, NULL), SIM_WHATIF_EVALUE);
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 2, 0, 1, &f, &v), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 0, 1, 0, &f, &v), SIM_WHATIF_EINVAL);
    assert_int_equal(sim_whatif_check_range(q, NULL, 4, 2, 0, NAN, 1, &f, &v), SIM_WHATIF_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse),          cmocka_unit_test(test_body_mass),
        cmocka_unit_test(test_check_range),
        cmocka_unit_test(test_muscle_changes), cmocka_unit_test(test_motion_consistency),
        cmocka_unit_test(test_window),         cmocka_unit_test(test_peaks),
        cmocka_unit_test(test_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
