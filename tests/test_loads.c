/* test_loads.c - the joint loads and powers of src/dyn/loads.c (MODEL.md 4b).
 *
 * Static holds against closed forms (each load the weight of the distal segments and its
 * moment arm, written out by hand for two poses); moving arms against an independent
 * Newton-Euler sum over the distal chain with finite-difference kinematics
 * (tests/loads_reference.h); the window reductions (peaks, frame percentages, energies)
 * against hand-computed values and an analytic integral. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/loads.h"
#include "dyn/newton.h"
#include "dyn_fixtures.h"
#include "loads_reference.h"

static const double G = 9.81;

static void assert_close(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("%s: got %.17g want %.17g (diff %.3g > %.3g)\n", what, got, want, fabs(got - want), tol);
        fail();
    }
}

static void run_frame(const dyn_model *m, const double q[13], const double qd[13], const double qdd[13],
                      double val[36], double power[9], dyn_newton_result *nr)
{
    assert_int_equal(dyn_newton_inverse(m, q, qd, qdd, nr), DYN_NEWTON_OK);
    assert_int_equal(dyn_loads_arm(m, nr, val, power), DYN_LOADS_OK);
}

/* Arm abducted 90 deg (horizontal, lateral along lab -Y), then the same with the elbow
 * flexed 90 deg and the arm hanging (forearm horizontal, forward along +X).  The trunk
 * turned about the vertical and moved changes no segment-frame component. */
static void test_static_closed_form(void **state)
{
    (void)state;
    const double bm = 86.2, mb = 0.145;
    dyn_model_arm_param p = fx_arm(bm, mb, 0);
    dyn_model m;
    assert_int_equal(dyn_model_arm_build(&p, &m), DYN_MODEL_OK);
    const double mu = 0.0263 * bm, mf = 0.0161 * bm, mh = 0.0065 * bm;
    const double L4 = p.upper_length, L5 = p.fore_length, L7 = p.hand_length;
    const double zero[13] = {0};
    for (int turned = 0; turned < 2; turned++) {
        double q[13] = {0};
        if (turned) {
            q[0] = 0.731;
            q[1] = -1.294;
            q[2] = 1.087;
            q[5] = 0.6435;
        }
        /* Pose A: abduction 90 deg.  H = Rx(-90): x_h = X, y_h = -Z, z_h = +Y (lab, before
         * the turn).  Every distal weight acts at a distance d lateral of the joint. */
        q[6] = M_PI / 2;
        double v[36], pw[9];
        dyn_newton_result nr;
        run_frame(&m, q, zero, zero, v, pw, &nr);
        const double Ws = G * (mu + mf + mh + mb), We = G * (mf + mh + mb), Ww = G * (mh + mb);
        const double Ms = G * (mu * L4 / 2 + mf * (L4 + L5 / 2) + mh * (L4 + L5 + L7 / 2) + mb * (L4 + L5 + L7));
        const double Me = G * (mf * L5 / 2 + mh * (L5 + L7 / 2) + mb * (L5 + L7));
        const double Mw = G * (mh * L7 / 2 + mb * L7);
        const double W[3] = {Ws, We, Ww}, Mm[3] = {Ms, Me, Mw};
        for (int j = 0; j < 3; j++) {
            const double *x = &v[12 * j];
            const double tol = 1e-9 * W[j], tolm = 1e-9 * Mm[j];
            /* distal (H = F = W here): up is -y */
            assert_close(x[0], 0, tol, "A distal Fx");
            assert_close(x[1], -W[j], tol, "A distal Fy");
            assert_close(x[2], 0, tol, "A distal Fz");
            assert_close(x[3], -Mm[j], tolm, "A distal Mx");
            assert_close(x[4], 0, tolm, "A distal My");
            assert_close(x[5], 0, tolm, "A distal Mz");
            /* proximal: T for the shoulder (up is z), H and F for elbow and wrist */
            if (j == 0) {
                assert_close(x[6], 0, tol, "A trunk Fx");
                assert_close(x[7], 0, tol, "A trunk Fy");
                assert_close(x[8], W[j], tol, "A trunk Fz");
                assert_close(x[9], -Mm[j], tolm, "A trunk Mx");
                assert_close(x[10], 0, tolm, "A trunk My");
                assert_close(x[11], 0, tolm, "A trunk Mz");
            } else {
                for (int k = 0; k < 6; k++)
                    assert_close(x[6 + k], x[k], 1e-9 * (k < 3 ? W[j] : Mm[j]), "A proximal = distal");
            }
        }
        for (int k = 0; k < 9; k++) assert_close(pw[k], 0, 1e-12, "static power");
        /* The arm slot: the forearm lateral and level. */
        double slot;
        assert_int_equal(dyn_loads_arm_slot(&nr, &slot), DYN_LOADS_OK);
        assert_close(slot, 0, 1e-9, "A arm slot");

        /* Pose B: arm hanging, elbow flexed 90 deg: F = H Ry(-90): x_f = +Z, y_f = Y,
         * z_f = -X (lab, before the turn); the forearm and hand reach forward. */
        q[6] = 0;
        q[9] = M_PI / 2;
        run_frame(&m, q, zero, zero, v, pw, &nr);
        const double Msb = G * (mf * L5 / 2 + mh * (L5 + L7 / 2) + mb * (L5 + L7));
        const double *s = &v[0], *e = &v[12], *w = &v[24];
        /* shoulder in H (= T here): up is z, the moment about y */
        const double sd[6] = {0, 0, Ws, 0, -Msb, 0};
        for (int k = 0; k < 6; k++) {
            assert_close(s[k], sd[k], 1e-9 * (k < 3 ? Ws : Msb), "B shoulder distal");
            assert_close(s[6 + k], sd[k], 1e-9 * (k < 3 ? Ws : Msb), "B shoulder trunk");
        }
        /* elbow in F: up is x_f, moment -Me about y_f; in H up is z */
        const double ed[6] = {We, 0, 0, 0, -Me, 0}, ep[6] = {0, 0, We, 0, -Me, 0};
        for (int k = 0; k < 6; k++) {
            assert_close(e[k], ed[k], 1e-9 * (k < 3 ? We : Me), "B elbow distal");
            assert_close(e[6 + k], ep[k], 1e-9 * (k < 3 ? We : Me), "B elbow humerus");
        }
        const double wd[6] = {Ww, 0, 0, 0, -Mw, 0};
        for (int k = 0; k < 6; k++) {
            assert_close(w[k], wd[k], 1e-9 * (k < 3 ? Ww : Mw), "B wrist distal");
            assert_close(w[6 + k], wd[k], 1e-9 * (k < 3 ? Ww : Mw), "B wrist forearm");
        }
        /* Abducted 90 deg and externally rotated 90 deg, the flexed elbow points the
         * forearm straight up: overhand, 90 deg. */
        q[8] = -M_PI / 2;
        q[6] = M_PI / 2;
        run_frame(&m, q, zero, zero, v, pw, &nr);
        assert_int_equal(dyn_loads_arm_slot(&nr, &slot), DYN_LOADS_OK);
        assert_close(slot, 90, 1e-9, "overhand arm slot");
    }
}

/* Sums of sines with exact derivatives (the model's own accelerations). */
typedef struct {
    double a[13], b[13], w[13], ph[13];
} sines;

static void sines_q(double t, double q[13], const void *ctx)
{
    const sines *s = ctx;
    for (int c = 0; c < 13; c++) q[c] = s->a[c] + s->b[c] * sin(s->w[c] * t + s->ph[c]);
}

static void sines_all(const sines *s, double t, double q[13], double qd[13], double qdd[13])
{
    for (int c = 0; c < 13; c++) {
        const double x = s->w[c] * t + s->ph[c];
        q[c] = s->a[c] + s->b[c] * sin(x);
        qd[c] = s->b[c] * s->w[c] * cos(x);
        qdd[c] = -s->b[c] * s->w[c] * s->w[c] * sin(x);
    }
}

/* Moving arms, with and without the ball: every component and power against the
 * independent sums of loads_reference.h, relative to the frame's largest value. */
static void test_moving_newton_euler(void **state)
{
    (void)state;
    uint64_t seed = 0x10ad5eedULL;
    for (int ball = 0; ball < 2; ball++) {
        const double bm = 78.9;
        dyn_model_arm_param p = fx_arm(bm, ball ? 0.145 : 0.0, 0);
        dyn_model m;
        assert_int_equal(dyn_model_arm_build(&p, &m), DYN_MODEL_OK);
        ref_arm ra = {.m = {0.5070 * bm, 0.0263 * bm, 0.0161 * bm, 0.0065 * bm},
                      .L4 = p.upper_length, .L5 = p.fore_length, .L7 = p.hand_length,
                      .r3 = p.upper_radius, .r6 = p.fore_radius, .r8 = p.hand_radius,
                      .ball = p.ball_mass, .g = G};
        memcpy(ra.ghjc, p.ghjc, sizeof ra.ghjc);
        sines s;
        for (int c = 0; c < 13; c++) {
            s.a[c] = fx_uniform(&seed, -1.0, 1.0);
            s.b[c] = c < 3 ? fx_uniform(&seed, 0.05, 0.6) : fx_uniform(&seed, 0.2, 1.5);
            s.w[c] = fx_uniform(&seed, 3.0, 25.0);
            s.ph[c] = fx_uniform(&seed, -3.0, 3.0);
        }
        for (int i = 0; i < 40; i++) {
            const double t = 0.0173 * i;
            double q[13], qd[13], qdd[13], v[36], pw[9], rv[36], rp[9], sc[9];
            sines_all(&s, t, q, qd, qdd);
            dyn_newton_result nr;
            run_frame(&m, q, qd, qdd, v, pw, &nr);
            ref_loads(&ra, sines_q, &s, t, 2e-4, rv, rp, sc);
            for (int j = 0; j < 3; j++) {
                double bigf = 0, bigm = 0;
                for (int k = 0; k < 12; k++) {
                    if ((k % 6) < 3)
                        bigf = fmax(bigf, fabs(rv[12 * j + k]));
                    else
                        bigm = fmax(bigm, fabs(rv[12 * j + k]));
                }
                for (int k = 0; k < 12; k++) {
                    char what[96];
                    snprintf(what, sizeof what, "ball %d frame %d joint %d component %d", ball, i, j, k);
                    assert_close(v[12 * j + k], rv[12 * j + k], 1e-7 * ((k % 6) < 3 ? bigf : bigm), what);
                }
                assert_close(pw[j], rp[j], 1e-7 * sc[j], "force power");
                assert_close(pw[3 + j], rp[3 + j], 1e-7 * sc[3 + j], "moment power");
                assert_close(pw[6 + j], rp[6 + j], 1e-7 * sc[6 + j], "proximal moment power");
                assert_true(sc[j] > 1.0 && sc[3 + j] > 1.0); /* the arm really moves */
            }
        }
    }
}

/* Work and energy: what arrives through each joint at the distal chain (transfer +
 * generation of dyn_loads_arm_energy), plus the moment work of the joints inside the chain,
 * over a stretch of motion equals the change of that chain's kinetic and potential energy,
 * computed independently (loads_reference.h). */
static void test_energy_balance(void **state)
{
    (void)state;
    uint64_t seed = 0xe4e59ULL;
    const double bm = 91.4;
    dyn_model_arm_param p = fx_arm(bm, 0.145, 0);
    dyn_model m;
    assert_int_equal(dyn_model_arm_build(&p, &m), DYN_MODEL_OK);
    ref_arm ra = {.m = {0.5070 * bm, 0.0263 * bm, 0.0161 * bm, 0.0065 * bm},
                  .L4 = p.upper_length, .L5 = p.fore_length, .L7 = p.hand_length,
                  .r3 = p.upper_radius, .r6 = p.fore_radius, .r8 = p.hand_radius,
                  .ball = p.ball_mass, .g = G};
    memcpy(ra.ghjc, p.ghjc, sizeof ra.ghjc);
    sines s;
    for (int c = 0; c < 13; c++) {
        s.a[c] = fx_uniform(&seed, -1.0, 1.0);
        s.b[c] = c < 3 ? fx_uniform(&seed, 0.05, 0.5) : fx_uniform(&seed, 0.2, 1.2);
        s.w[c] = fx_uniform(&seed, 3.0, 20.0);
        s.ph[c] = fx_uniform(&seed, -3.0, 3.0);
    }
    const size_t n = 4001;
    const double T = 0.4, h = T / (double)(n - 1);
    double *pw = malloc(n * DYN_LOADS_NPOWER * sizeof *pw);
    assert_non_null(pw);
    for (size_t i = 0; i < n; i++) {
        double q[13], qd[13], qdd[13], v[36];
        sines_all(&s, h * (double)i, q, qd, qdd);
        dyn_newton_result nr;
        run_frame(&m, q, qd, qdd, v, &pw[i * DYN_LOADS_NPOWER], &nr);
    }
    double e[DYN_LOADS_NJOINT][3];
    size_t skipped;
    assert_int_equal(dyn_loads_arm_energy(pw, n, 0, n - 1, h, e, &skipped), DYN_LOADS_OK);
    assert_int_equal(skipped, 0);
    for (int j = 0; j < 3; j++) {
        const double e0 = ref_chain_energy(&ra, sines_q, &s, 0.0, 1e-4, j);
        const double e1 = ref_chain_energy(&ra, sines_q, &s, T, 1e-4, j);
        /* what arrived through the joint (transfer + generation), and the moment work of the
         * joints inside the chain (the elbow's and wrist's muscles work on the shoulder's
         * distal chain too) */
        double in = e[j][0] + e[j][1], size = fabs(e[j][0]) + e[j][1];
        for (int k = j + 1; k < 3; k++) {
            in += e[k][1] - e[k][2];
            size += e[k][1] + e[k][2];
        }
        assert_true(size > 1.0);
        assert_close(in, e1 - e0, 1e-5 * size, "energy into the distal chain");
    }
    free(pw);
}

static void test_frame_pct_and_peak(void **state)
{
    (void)state;
    const size_t ev[4] = {10, 60, 75, 110};
    const double lin[4] = {0, 50, 65, 100}, reg[4] = {0, 55, 68, 100};
    assert_close(dyn_loads_frame_pct(10, ev, lin), 0, 1e-12, "pct FC");
    assert_close(dyn_loads_frame_pct(37, ev, lin), 27, 1e-12, "pct linear");
    assert_close(dyn_loads_frame_pct(110, ev, lin), 100, 1e-12, "pct MIR");
    assert_close(dyn_loads_frame_pct(35, ev, reg), 55.0 * 25 / 50, 1e-12, "pct registered, FC..MER");
    assert_close(dyn_loads_frame_pct(70, ev, reg), 55 + 13.0 * 10 / 15, 1e-12, "pct registered, MER..BR");
    assert_close(dyn_loads_frame_pct(92.5, ev, reg), 68 + 32.0 * 17.5 / 35, 1e-12, "pct registered, BR..MIR");
    assert_close(dyn_loads_frame_pct(5, ev, lin), -5, 1e-12, "pct before FC");
    const size_t same[4] = {10, 60, 60, 110};
    const double same_pct[4] = {0, 50, 50, 100};
    assert_close(dyn_loads_frame_pct(60, same, same_pct), 50, 1e-12, "MER = BR");
    assert_close(dyn_loads_frame_pct(85, same, same_pct), 75, 1e-12, "after MER = BR");

    /* series in column 1 of a 2-wide array */
    const double x[2 * 7] = {9, 1.5, 9, -2.25, 9, NAN, 9, 4.75, 9, 4.75, 9, -2.25, 9, 100};
    double mx, mn;
    size_t ax, an;
    assert_int_equal(dyn_loads_peak(x + 1, 7, 2, 0, 5, &mx, &ax, &mn, &an), DYN_LOADS_OK);
    assert_close(mx, 4.75, 0, "max");
    assert_int_equal(ax, 3);
    assert_close(mn, -2.25, 0, "min");
    assert_int_equal(an, 1);
    assert_int_equal(dyn_loads_peak(x + 1, 7, 2, 2, 2, &mx, &ax, &mn, &an), DYN_LOADS_OK);
    assert_true(isnan(mx) && isnan(mn));
    assert_int_equal(ax, (size_t)-1);
    assert_int_equal(an, (size_t)-1);
    assert_int_equal(dyn_loads_peak(x + 1, 7, 2, 3, 2, &mx, &ax, &mn, &an), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_peak(x + 1, 7, 2, 0, 7, &mx, &ax, &mn, &an), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_peak(x + 1, 7, 0, 0, 6, &mx, &ax, &mn, &an), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_peak(NULL, 7, 2, 0, 6, &mx, &ax, &mn, &an), DYN_LOADS_EINVAL);
}

/* Energies: a piecewise-linear series by hand, then p = A sin(w t) over 1.5 periods, whose
 * positive part integrates to 4 A / w... (two positive half waves of 2A/w, one negative). */
static void test_energy(void **state)
{
    (void)state;
    const double p3[3] = {1, -1, 3};
    double net, pos, neg;
    size_t skipped;
    assert_int_equal(dyn_loads_energy(p3, NULL, 3, 1, 0, 2, 0.5, &net, &pos, &neg, &skipped), DYN_LOADS_OK);
    /* [0, 0.5]: +1 -> -1 crosses at the middle: triangles of 0.125 each; [0.5, 1]: -1 -> 3
     * crosses at a quarter: 0.0625 negative, 0.5625 positive. */
    assert_close(pos, 0.125 + 0.5625, 1e-15, "pos");
    assert_close(neg, 0.125 + 0.0625, 1e-15, "neg");
    assert_close(net, 0.5, 1e-15, "net");
    assert_int_equal(skipped, 0);

    const double A = 37.3, w = 2 * M_PI * 1.7, T = 1.5 * 2 * M_PI / w;
    const size_t n = 20001;
    const double h = T / (double)(n - 1);
    double *p = malloc(2 * n * sizeof *p);
    assert_non_null(p);
    for (size_t i = 0; i < n; i++) {
        p[2 * i] = A * sin(w * h * (double)i);
        p[2 * i + 1] = -1;
    }
    assert_int_equal(dyn_loads_energy(p, NULL, n, 2, 0, n - 1, h, &net, &pos, &neg, &skipped), DYN_LOADS_OK);
    /* Over [0, 3 pi / w]: positive half waves on [0, pi/w] and [2pi/w, 3pi/w], 2A/w each;
     * the negative one on [pi/w, 2pi/w]. */
    assert_close(pos, 4 * A / w, 1e-7 * 4 * A / w, "sine pos");
    assert_close(neg, 2 * A / w, 1e-7 * 2 * A / w, "sine neg");
    assert_close(net, 2 * A / w, 1e-7 * 2 * A / w, "sine net");
    /* A NaN drops its two pieces. */
    p[2 * 100] = NAN;
    assert_int_equal(dyn_loads_energy(p, NULL, n, 2, 0, n - 1, h, &net, &pos, &neg, &skipped), DYN_LOADS_OK);
    assert_int_equal(skipped, 2);
    assert_int_equal(dyn_loads_energy(p, NULL, n, 2, 5, 4, h, &net, &pos, &neg, &skipped), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_energy(p, NULL, n, 2, 0, n, h, &net, &pos, &neg, &skipped), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_energy(p, NULL, n, 2, 0, 3, 0.0, &net, &pos, &neg, &skipped), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_energy(p, NULL, n, 0, 0, 3, h, &net, &pos, &neg, &skipped), DYN_LOADS_EINVAL);
    free(p);
}

static void test_errors(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(80, 0.145, 0);
    dyn_model m;
    assert_int_equal(dyn_model_arm_build(&p, &m), DYN_MODEL_OK);
    const double z[13] = {0};
    dyn_newton_result nr;
    double v[36], pw[9], deg;
    assert_int_equal(dyn_newton_inverse(&m, z, z, z, &nr), DYN_NEWTON_OK);
    assert_int_equal(dyn_loads_arm(NULL, &nr, v, pw), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_arm(&m, NULL, v, pw), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_arm(&m, &nr, NULL, pw), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_arm(&m, &nr, v, NULL), DYN_LOADS_EINVAL);
    assert_int_equal(dyn_loads_arm_slot(NULL, &deg), DYN_LOADS_EINVAL);
    dyn_model other = m;
    other.body[DYN_MODEL_ARM_HAND].parent = DYN_MODEL_ARM_UPPER; /* not the arm's tree */
    assert_int_equal(dyn_loads_arm(&other, &nr, v, pw), DYN_LOADS_EINVAL);
    for (int s = 0; s <= DYN_LOADS_NSTATUS; s++) assert_non_null(dyn_loads_strerror(s));
    assert_string_equal(dyn_loads_strerror(-1), "loads: unknown status");
    assert_string_equal(dyn_loads_strerror(DYN_LOADS_OK), "success");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_closed_form),
        cmocka_unit_test(test_moving_newton_euler),
        cmocka_unit_test(test_energy_balance),
        cmocka_unit_test(test_frame_pct_and_peak),
        cmocka_unit_test(test_energy),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
