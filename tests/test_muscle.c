/* test_muscle.c - the muscle elements (src/dyn/muscle.c and their geometry through
 * lagrange.c): the single-hinge law of cosines of MODEL.md 5 (dissertation Eq. 40,
 * Table 7) and its derivative as the moment arm, the Hill factor's closed forms, the
 * default constants, the generalized force, and every error path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "dyn/lagrange.h"
#include "dyn/muscle.h"
#include "dyn_fixtures.h"

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

/* The dissertation's forms: l_B = sqrt(L4^2 + i^2 + 2 L4 i cos f), l_T with -. */
static double law_of_cosines(double l4, double i, double f, double sign)
{
    return sqrt(l4 * l4 + i * i + sign * 2.0 * l4 * i * cos(f));
}

/* A humerus fixed in the lab and a forearm hinged at the elbow, as MODEL.md 3 places it
 * (flexion about y_h, R_F = R_H Ry(-flex)), with biceps and triceps. */
static dyn_model hinge(double l4, double ib, double it)
{
    dyn_model md;
    const double g[3] = {0, 0, -9.81};
    assert_int_equal(dyn_model_init(&md, 1, g), DYN_MODEL_OK);
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    b.parent = DYN_MODEL_GROUND;
    b.offset[2] = 1.41;
    b.mass = 2.2;
    b.com[2] = -l4 / 2;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    memset(&b, 0, sizeof b);
    b.parent = 0;
    b.offset[2] = -l4;
    b.nprim = 1;
    b.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 1, -1.0, 0};
    b.mass = 1.37;
    b.com[2] = -0.13;
    b.inertia[0] = b.inertia[1] = 0.0081;
    assert_int_equal(dyn_model_add_body(&md, &b, NULL), DYN_MODEL_OK);
    dyn_model_muscle mu;
    memset(&mu, 0, sizeof mu);
    mu.origin_body = 0;
    mu.insertion_body = 1;
    mu.law = fx_law(8.2, 0.27);
    mu.insertion[2] = -ib;
    assert_int_equal(dyn_model_add_muscle(&md, &mu, NULL), DYN_MODEL_OK);
    mu.law = fx_law(40.0, 0.27);
    mu.insertion[2] = it;
    assert_int_equal(dyn_model_add_muscle(&md, &mu, NULL), DYN_MODEL_OK);
    return md;
}

static void test_single_hinge_law_of_cosines(void **state)
{
    (void)state;
    const double l4 = 0.3117, ib = 0.02, it = 0.0213;
    dyn_model md = hinge(l4, ib, it);
    for (double f = -0.15; f < 2.7; f += 0.0373) {
        const double fd = 1.917, fdd = -43.1;
        dyn_lagrange_result r;
        assert_int_equal(dyn_lagrange_inverse(&md, &f, &fd, &fdd, &r), DYN_LAGRANGE_OK);
        const double lb = law_of_cosines(l4, ib, f, 1.0), lt = law_of_cosines(l4, it, f, -1.0);
        assert_close(r.length[0], lb, 1e-15);
        assert_close(r.length[1], lt, 1e-15);
        /* Moment arm = d l / d flexion: the formula's central difference (test only) and
         * its derivative by hand, -+ L4 i sin f / l. */
        const double h = 1e-6;
        const double fdb = (law_of_cosines(l4, ib, f + h, 1) - law_of_cosines(l4, ib, f - h, 1)) /
                           (2 * h);
        const double fdt = (law_of_cosines(l4, it, f + h, -1) - law_of_cosines(l4, it, f - h, -1)) /
                           (2 * h);
        assert_close(r.moment_arm[0][0], fdb, 1e-9);
        assert_close(r.moment_arm[1][0], fdt, 1e-9);
        assert_close(r.moment_arm[0][0], -l4 * ib * sin(f) / lb, 1e-15);
        assert_close(r.moment_arm[1][0], l4 * it * sin(f) / lt, 1e-15);
        assert_close(r.velocity[0], r.moment_arm[0][0] * fd, 1e-15);
        /* The muscle's generalized force on flexion. */
        const dyn_muscle_law *lw = &md.muscle[0].law;
        const double vb = r.velocity[0];
        const double alpha = dyn_muscle_alpha(lw, vb);
        const double force =
            lw->k1 * (lb - lw->e1) + lw->k2 * (lb - lw->e2) + alpha * lw->mu * vb;
        assert_close(r.force[0], force, 1e-9 * fabs(force));
        assert_close(r.muscle_q[0][0], -force * r.moment_arm[0][0], 1e-9 * fabs(force));
        /* Its spring part is the derivative of the spring energy (finite difference of the
         * closed-form length, test only). */
        const double e_hi = dyn_muscle_energy(lw, law_of_cosines(l4, ib, f + h, 1));
        const double e_lo = dyn_muscle_energy(lw, law_of_cosines(l4, ib, f - h, 1));
        double spring;
        (void)dyn_muscle_tension(lw, lb, vb, &spring, NULL);
        const double dedf = (e_hi - e_lo) / (2 * h);
        assert_close(spring * r.moment_arm[0][0], dedf, 1e-6 * (fabs(dedf) + 1));
    }
}

/* In the whole arm the biceps still obeys the single-hinge law whatever the other
 * coordinates do, since it runs from the GHJC to the forearm. */
static void test_arm_biceps(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(82.1, 0, 1);
    dyn_model md;
    assert_int_equal(dyn_model_arm_build(&p, &md), DYN_MODEL_OK);
    uint64_t s = 0xb1cebULL;
    for (int i = 0; i < 300; i++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        for (size_t k = 6; k < 13; k++) q[k] *= 0.5;
        dyn_lagrange_result r;
        assert_int_equal(dyn_lagrange_inverse(&md, q, qd, qdd, &r), DYN_LAGRANGE_OK);
        const double f = q[DYN_MODEL_ARM_ELBOW_FLEX];
        assert_close(r.length[DYN_MODEL_ARM_BICEPS], law_of_cosines(p.upper_length, 0.02, f, 1), 1e-14);
        assert_close(r.length[DYN_MODEL_ARM_TRICEPS], law_of_cosines(p.upper_length, 0.02, f, -1),
                     1e-14);
        for (size_t k = 0; k < 13; k++) {
            if (k == DYN_MODEL_ARM_ELBOW_FLEX) continue;
            assert_close(r.moment_arm[DYN_MODEL_ARM_BICEPS][k], 0.0, 0.0);
            assert_close(r.muscle_q[DYN_MODEL_ARM_TRICEPS][k], 0.0, 0.0);
        }
    }
}

static dyn_muscle_law hill_law(void)
{
    dyn_muscle_law law;
    memset(&law, 0, sizeof law);
    law.k1 = 1843.0;
    law.e1 = 0.212;
    law.k2 = 9120.0;
    law.e2 = 0.207;
    law.mu = 213.0;
    law.hill = 1;
    law.vmax = 2.37;
    law.hill_short = 0.25;
    law.hill_len_max = 1.8;
    law.hill_len = 0.17;
    return law;
}

static void test_alpha(void **state)
{
    (void)state;
    dyn_muscle_law law = hill_law();
    const double vm = law.vmax;
    assert_close(dyn_muscle_alpha(&law, 0.0), 1.0, 0.0);
    /* Shortening v' = 0.5: (1 - 0.5) / (1 + 0.5 / 0.25) = 1/6. */
    assert_close(dyn_muscle_alpha(&law, -0.5 * vm), 1.0 / 6.0, 1e-15);
    assert_close(dyn_muscle_alpha(&law, -vm), 0.0, 1e-15);
    assert_close(dyn_muscle_alpha(&law, -1.7 * vm), 0.0, 0.0);
    /* Lengthening v' = 0.17: 1.8 - 0.8 / 2 = 1.4; far out it tends to 1.8. */
    assert_close(dyn_muscle_alpha(&law, 0.17 * vm), 1.4, 1e-15);
    assert_close(dyn_muscle_alpha(&law, 1e6 * vm), 1.8, 1e-6);
    /* Continuous at rest from both sides. */
    assert_close(dyn_muscle_alpha(&law, 1e-12), 1.0, 1e-10);
    assert_close(dyn_muscle_alpha(&law, -1e-12), 1.0, 1e-10);
    law.hill = 0;
    assert_close(dyn_muscle_alpha(&law, -0.5 * vm), 1.0, 0.0);
    assert_close(dyn_muscle_alpha(&law, 3.0), 1.0, 0.0);
}

static void test_tension_energy(void **state)
{
    (void)state;
    dyn_muscle_law law = hill_law();
    double spring, damper;
    const double l = 0.2291, v = -0.5 * law.vmax;
    const double t = dyn_muscle_tension(&law, l, v, &spring, &damper);
    assert_close(spring, 1843.0 * (l - 0.212) + 9120.0 * (l - 0.207), 1e-10);
    assert_close(damper, (1.0 / 6.0) * 213.0 * v, 1e-10);
    assert_close(t, spring + damper, 1e-12);
    assert_close(dyn_muscle_tension(&law, l, v, NULL, NULL), t, 0.0);
    assert_close(dyn_muscle_energy(&law, l),
                 0.5 * 1843.0 * (l - 0.212) * (l - 0.212) + 0.5 * 9120.0 * (l - 0.207) * (l - 0.207),
                 1e-12);
}

static void test_defaults(void **state)
{
    (void)state;
    /* Pectoralis major, Holzbaur via the dissertation's Table 1: 15.9 cm^2, 20.2 cm. */
    dyn_muscle_default_in in = {15.9, 0.202, 35.0, 0.5, 0.1, 10.0, 0.25, 1.8, 0.17};
    dyn_muscle_law law;
    assert_int_equal(dyn_muscle_defaults(&in, &law), DYN_MUSCLE_OK);
    const double fmax = 35.0 * 15.9; /* 556.5 N */
    assert_close(law.e1, 0.202, 0.0);
    assert_close(law.e2, 0.202, 0.0);
    assert_close(law.k1, fmax / 0.101, 1e-9);
    assert_close(law.k2, fmax / 0.0202, 1e-9);
    assert_close(law.vmax, 2.02, 1e-15);
    assert_close(law.mu, fmax / 2.02, 1e-12);
    assert_int_equal(law.hill, 1);
    assert_close(law.hill_short, 0.25, 0.0);
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_OK);
    /* K1 reaches F_max at 50 % strain, K2 at 10 %. */
    assert_close(law.k1 * 0.5 * 0.202, fmax, 1e-9);
    assert_close(law.k2 * 0.1 * 0.202, fmax, 1e-9);
}

static void test_errors(void **state)
{
    (void)state;
    dyn_muscle_default_in in = {15.9, 0.202, 35.0, 0.5, 0.1, 10.0, 0.25, 1.8, 0.17};
    dyn_muscle_law law = hill_law(), keep = law;
    assert_int_equal(dyn_muscle_defaults(NULL, &law), DYN_MUSCLE_EINVAL);
    assert_int_equal(dyn_muscle_defaults(&in, NULL), DYN_MUSCLE_EINVAL);
    double *fields[] = {&in.pcsa_cm2,       &in.rest_length,  &in.sigma_n_cm2,
                        &in.passive_strain, &in.active_strain, &in.vmax_rest_per_s,
                        &in.hill_short,     &in.hill_len_max,  &in.hill_len};
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++) {
        const double save = *fields[i];
        *fields[i] = NAN;
        assert_int_equal(dyn_muscle_defaults(&in, &law), DYN_MUSCLE_EINVAL);
        *fields[i] = i < 2 ? -1.0 : (i == 7 ? 0.5 : 0.0);
        if (i == 2) *fields[i] = -35.0;
        assert_int_equal(dyn_muscle_defaults(&in, &law), DYN_MUSCLE_ERANGE);
        *fields[i] = save;
    }
    assert_memory_equal(&law, &keep, sizeof law); /* untouched on error */

    assert_int_equal(dyn_muscle_check(NULL), DYN_MUSCLE_EINVAL);
    law.k2 = INFINITY;
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_EINVAL);
    law = keep;
    law.mu = -1.0;
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_ERANGE);
    law = keep;
    law.vmax = 0.0;
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_ERANGE);
    law.hill = 0; /* vmax does not matter without the Hill factor */
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_OK);
    law = keep;
    law.hill_len = NAN;
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_EINVAL);
    law = keep;
    law.hill_len_max = 0.9;
    assert_int_equal(dyn_muscle_check(&law), DYN_MUSCLE_ERANGE);

    /* A model refuses a bad law. */
    dyn_model md = hinge(0.31, 0.02, 0.02);
    dyn_model_muscle mu = md.muscle[0];
    mu.law.k1 = -3;
    assert_int_equal(dyn_model_add_muscle(&md, &mu, NULL), DYN_MODEL_EMUSCLE);

    for (int c = 0; c < DYN_MUSCLE_NSTATUS; c++) assert_true(strlen(dyn_muscle_strerror(c)) > 0);
    assert_string_equal(dyn_muscle_strerror(DYN_MUSCLE_NSTATUS), "muscle: unknown status");
    assert_string_equal(dyn_muscle_strerror(-1), "muscle: unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_hinge_law_of_cosines),
        cmocka_unit_test(test_arm_biceps),
        cmocka_unit_test(test_alpha),
        cmocka_unit_test(test_tension_energy),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
