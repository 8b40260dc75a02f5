/* test_model.c - the mechanism description (src/dyn/model.c): validation of bodies,
 * muscles and whole models, the cylinder inertias of MODEL.md 4, the arm builder against
 * MODEL.md 3's rotation conventions (shoulder muscle lengths from matrices multiplied out
 * here), the attachment table of MODEL.md 5, and every error path. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "dyn/lagrange.h"
#include "dyn/model.h"
#include "dyn_fixtures.h"

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

static const double GRAV[3] = {0, 0, -9.81};

static dyn_model_body simple_body(int parent, size_t coord)
{
    dyn_model_body b;
    memset(&b, 0, sizeof b);
    strcpy(b.name, "link");
    b.parent = parent;
    b.nprim = 1;
    b.prim[0] = (dyn_model_prim){DYN_MODEL_PRIM_ROT, 2, 1.0, coord};
    b.mass = 1.25;
    b.inertia[0] = b.inertia[1] = b.inertia[2] = 0.01;
    return b;
}

static void test_cylinder(void **state)
{
    (void)state;
    double I[3];
    dyn_model_cylinder_inertia(2.31, 0.047, 0.312, I);
    assert_close(I[0], 2.31 * (3 * 0.047 * 0.047 + 0.312 * 0.312) / 12, 1e-16);
    assert_close(I[1], I[0], 0.0);
    assert_close(I[2], 0.5 * 2.31 * 0.047 * 0.047, 1e-17);
}

static void test_body_validation(void **state)
{
    (void)state;
    dyn_model m;
    assert_int_equal(dyn_model_init(NULL, 1, GRAV), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_init(&m, 1, NULL), DYN_MODEL_EINVAL);
    const double gnan[3] = {0, NAN, 0};
    assert_int_equal(dyn_model_init(&m, 1, gnan), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_init(&m, 0, GRAV), DYN_MODEL_ECOORD);
    assert_int_equal(dyn_model_init(&m, DYN_MODEL_MAX_COORDS + 1, GRAV), DYN_MODEL_ECOORD);
    assert_int_equal(dyn_model_init(&m, 2, GRAV), DYN_MODEL_OK);

    dyn_model_body b = simple_body(DYN_MODEL_GROUND, 0);
    assert_int_equal(dyn_model_add_body(NULL, &b, NULL), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_add_body(&m, NULL, NULL), DYN_MODEL_EINVAL);
    dyn_model_body e = b;
    e.mass = -0.1;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ERANGE);
    e = b;
    e.inertia[1] = -1e-3;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ERANGE);
    e = b;
    e.com[2] = NAN;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_EINVAL);
    e = b;
    e.offset[0] = INFINITY;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_EINVAL);
    e = b;
    e.offset_rate[2] = NAN;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_EINVAL);
    e = b;
    e.offset_accel[1] = -INFINITY;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_EINVAL);
    e = b;
    e.mass = NAN;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_EINVAL);
    e = b;
    e.parent = 0; /* no body 0 yet */
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ETOPOLOGY);
    e.parent = -2;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ETOPOLOGY);
    e = b;
    e.nprim = DYN_MODEL_MAX_PRIMS + 1;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_EFULL);
    e = b;
    e.prim[0].kind = 2;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ERANGE);
    e = b;
    e.prim[0].axis = 3;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ERANGE);
    e = b;
    e.prim[0].sign = 0.5;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ERANGE);
    e = b;
    e.prim[0].coord = 2;
    assert_int_equal(dyn_model_add_body(&m, &e, NULL), DYN_MODEL_ECOORD);
    assert_int_equal(m.nbody, 0); /* nothing was added on error */

    size_t idx = 99;
    assert_int_equal(dyn_model_add_body(&m, &b, &idx), DYN_MODEL_OK);
    assert_int_equal(idx, 0);
    /* Coordinate 1 is not used yet: a whole-model check refuses. */
    assert_int_equal(dyn_model_check(&m), DYN_MODEL_ECOORD);
    dyn_model_body c = simple_body(0, 1);
    assert_int_equal(dyn_model_add_body(&m, &c, &idx), DYN_MODEL_OK);
    assert_int_equal(idx, 1);
    assert_int_equal(dyn_model_check(&m), DYN_MODEL_OK);
    for (size_t i = 2; i < DYN_MODEL_MAX_BODIES; i++)
        assert_int_equal(dyn_model_add_body(&m, &c, NULL), DYN_MODEL_OK);
    assert_int_equal(dyn_model_add_body(&m, &c, NULL), DYN_MODEL_EFULL);

    /* Whole-model checks of a struct edited by hand. */
    assert_int_equal(dyn_model_check(NULL), DYN_MODEL_EINVAL);
    dyn_model bad = m;
    bad.ncoord = 0;
    assert_int_equal(dyn_model_check(&bad), DYN_MODEL_ECOORD);
    bad = m;
    bad.nbody = DYN_MODEL_MAX_BODIES + 1;
    assert_int_equal(dyn_model_check(&bad), DYN_MODEL_EFULL);
    bad = m;
    bad.gravity[2] = NAN;
    assert_int_equal(dyn_model_check(&bad), DYN_MODEL_EINVAL);
    bad = m;
    bad.body[3].parent = 5;
    assert_int_equal(dyn_model_check(&bad), DYN_MODEL_ETOPOLOGY);
}

static void test_muscle_validation(void **state)
{
    (void)state;
    dyn_model m;
    assert_int_equal(dyn_model_init(&m, 1, GRAV), DYN_MODEL_OK);
    dyn_model_body b = simple_body(DYN_MODEL_GROUND, 0);
    assert_int_equal(dyn_model_add_body(&m, &b, NULL), DYN_MODEL_OK);
    dyn_model_muscle mu;
    memset(&mu, 0, sizeof mu);
    strcpy(mu.name, "spring");
    mu.origin_body = DYN_MODEL_GROUND;
    mu.insertion_body = 0;
    mu.insertion[0] = 0.2;
    mu.law = fx_law(10.0, 0.2);
    assert_int_equal(dyn_model_add_muscle(NULL, &mu, NULL), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_add_muscle(&m, NULL, NULL), DYN_MODEL_EINVAL);
    dyn_model_muscle e = mu;
    e.insertion_body = 1;
    assert_int_equal(dyn_model_add_muscle(&m, &e, NULL), DYN_MODEL_ETOPOLOGY);
    e = mu;
    e.origin_body = -4;
    assert_int_equal(dyn_model_add_muscle(&m, &e, NULL), DYN_MODEL_ETOPOLOGY);
    e = mu;
    e.origin[1] = NAN;
    assert_int_equal(dyn_model_add_muscle(&m, &e, NULL), DYN_MODEL_EINVAL);
    e = mu;
    e.law.k2 = -5;
    assert_int_equal(dyn_model_add_muscle(&m, &e, NULL), DYN_MODEL_EMUSCLE);
    size_t idx = 7;
    assert_int_equal(dyn_model_add_muscle(&m, &mu, &idx), DYN_MODEL_OK);
    assert_int_equal(idx, 0);
    for (size_t i = 1; i < DYN_MODEL_MAX_MUSCLES; i++)
        assert_int_equal(dyn_model_add_muscle(&m, &mu, NULL), DYN_MODEL_OK);
    assert_int_equal(dyn_model_add_muscle(&m, &mu, NULL), DYN_MODEL_EFULL);
    assert_int_equal(dyn_model_check(&m), DYN_MODEL_OK);
    dyn_model bad = m;
    bad.muscle[2].law.mu = -1;
    assert_int_equal(dyn_model_check(&bad), DYN_MODEL_EMUSCLE);
    bad = m;
    bad.nmuscle = DYN_MODEL_MAX_MUSCLES + 1;
    assert_int_equal(dyn_model_check(&bad), DYN_MODEL_EFULL);

    unsigned char spans[DYN_MODEL_MAX_COORDS];
    assert_int_equal(dyn_model_muscle_spans(&m, 0, spans), DYN_MODEL_OK);
    assert_int_equal(spans[0], 1);
    assert_int_equal(dyn_model_muscle_spans(NULL, 0, spans), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_muscle_spans(&m, 0, NULL), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_muscle_spans(&m, DYN_MODEL_MAX_MUSCLES, spans), DYN_MODEL_ETOPOLOGY);
    bad = m;
    bad.muscle[1].insertion_body = 3;
    assert_int_equal(dyn_model_muscle_spans(&bad, 1, spans), DYN_MODEL_ETOPOLOGY);
}

/* Rotation matrices written out (MODEL.md 3: right-hand rotations about fixed axes). */
static void rx(double a, double R[3][3])
{
    const double c = cos(a), s = sin(a);
    double M[3][3] = {{1, 0, 0}, {0, c, -s}, {0, s, c}};
    memcpy(R, M, sizeof M);
}
static void ry(double a, double R[3][3])
{
    const double c = cos(a), s = sin(a);
    double M[3][3] = {{c, 0, s}, {0, 1, 0}, {-s, 0, c}};
    memcpy(R, M, sizeof M);
}
static void rz(double a, double R[3][3])
{
    const double c = cos(a), s = sin(a);
    double M[3][3] = {{c, -s, 0}, {s, c, 0}, {0, 0, 1}};
    memcpy(R, M, sizeof M);
}
static void matmul(double A[3][3], double B[3][3], double C[3][3])
{
    double T[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) T[i][j] = A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j];
    memcpy(C, T, sizeof T);
}

/* The shoulder elements' lengths follow R_H = R_T Rx(-abd) Ry(hz) Rz(ax) in the trunk
 * frame (the trunk's own pose cannot change them). */
static void test_arm_conventions(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(86.0, 0.145, 1);
    dyn_model m;
    assert_int_equal(dyn_model_arm_build(&p, &m), DYN_MODEL_OK);
    assert_int_equal(m.ncoord, DYN_MODEL_ARM_NCOORD);
    assert_int_equal(m.nbody, DYN_MODEL_ARM_NBODY);
    assert_int_equal(m.nmuscle, DYN_MODEL_ARM_NMUSCLE);
    assert_string_equal(m.muscle[DYN_MODEL_ARM_PEC_MAJOR].name, "pectoralis_major");
    assert_close(m.body[DYN_MODEL_ARM_UPPER].mass, 0.0263 * 86.0, 1e-15);
    assert_close(m.body[DYN_MODEL_ARM_BALL].mass, 0.145, 0.0);
    assert_close(m.body[DYN_MODEL_ARM_TRUNK].com[2], 0.5 * p.trunk_length, 0.0);
    assert_close(m.body[DYN_MODEL_ARM_HAND].inertia[2], 0.5 * 0.0065 * 86.0 * 0.0347 * 0.0347, 1e-15);
    /* MODEL.md 5 attachments. */
    assert_close(p.muscle[DYN_MODEL_ARM_DELTOID].insertion[2], -0.45 * p.upper_length, 1e-16);
    assert_close(p.muscle[DYN_MODEL_ARM_DELTOID].insertion[1], -0.01, 0.0);
    assert_close(p.muscle[DYN_MODEL_ARM_INFRASPINATUS].origin[1], -0.1768 + 0.08, 1e-16);
    assert_close(p.muscle[DYN_MODEL_ARM_INFRASPINATUS].origin[2], 0.4905 - 0.05, 1e-16);
    assert_close(p.muscle[DYN_MODEL_ARM_TRICEPS].insertion[2], 0.02, 0.0);

    uint64_t s = 0xa11ce5ULL;
    for (int i = 0; i < 200; i++) {
        double q[13], qd[13], qdd[13];
        fx_state(&s, 13, q, qd, qdd);
        for (size_t k = 6; k < 13; k++) q[k] *= 0.6;
        dyn_lagrange_result r;
        assert_int_equal(dyn_lagrange_inverse(&m, q, qd, qdd, &r), DYN_LAGRANGE_OK);
        double A[3][3], B[3][3], C[3][3], R[3][3];
        rx(-q[DYN_MODEL_ARM_GH_ABD], A);
        ry(q[DYN_MODEL_ARM_GH_HABD], B);
        rz(q[DYN_MODEL_ARM_GH_AXIAL], C);
        matmul(A, B, R);
        matmul(R, C, R);
        const size_t sh[3] = {DYN_MODEL_ARM_DELTOID, DYN_MODEL_ARM_PEC_MAJOR, DYN_MODEL_ARM_INFRASPINATUS};
        for (int j = 0; j < 3; j++) {
            const double *ins = p.muscle[sh[j]].insertion, *org = p.muscle[sh[j]].origin;
            double d2 = 0;
            for (int a = 0; a < 3; a++) {
                const double x = p.ghjc[a] + R[a][0] * ins[0] + R[a][1] * ins[1] +
                                 R[a][2] * ins[2] - org[a];
                d2 += x * x;
            }
            assert_close(r.length[sh[j]], sqrt(d2), 1e-14);
        }
    }
    /* Abduction raises the humerus laterally (-Y of the trunk) and the deltoid shortens. */
    double q[13] = {0}, z[13] = {0};
    dyn_lagrange_result r0, r1;
    assert_int_equal(dyn_lagrange_inverse(&m, q, z, z, &r0), DYN_LAGRANGE_OK);
    q[DYN_MODEL_ARM_GH_ABD] = 0.5;
    assert_int_equal(dyn_lagrange_inverse(&m, q, z, z, &r1), DYN_LAGRANGE_OK);
    assert_true(r1.length[DYN_MODEL_ARM_DELTOID] < r0.length[DYN_MODEL_ARM_DELTOID]);
    assert_true(r0.moment_arm[DYN_MODEL_ARM_DELTOID][DYN_MODEL_ARM_GH_ABD] < 0);
}

static void test_arm_errors(void **state)
{
    (void)state;
    dyn_model_arm_param p = fx_arm(86.0, 0.145, 1), e;
    dyn_model m;
    assert_int_equal(dyn_model_arm_build(NULL, &m), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_arm_build(&p, NULL), DYN_MODEL_EINVAL);
    e = p;
    e.fore_radius = NAN;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_EINVAL);
    e = p;
    e.ghjc[1] = INFINITY;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_EINVAL);
    e = p;
    e.gravity[0] = NAN;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_EINVAL);
    e = p;
    e.body_mass = 0;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_ERANGE);
    e = p;
    e.frac_hand = -0.0065;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_ERANGE);
    e = p;
    e.ball_mass = -0.145;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_ERANGE);
    e = p;
    e.upper_length = 0;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_ERANGE);
    e = p;
    e.hand_radius = -0.01;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_ERANGE);
    e = p;
    e.muscle[DYN_MODEL_ARM_DELTOID].law.k1 = -1;
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_EMUSCLE);
    e.with_muscles = 0; /* laws are not looked at without muscles */
    assert_int_equal(dyn_model_arm_build(&e, &m), DYN_MODEL_OK);
    assert_int_equal(m.nmuscle, 0);

    dyn_model_arm_landmarks lm = {.upper_length = 0.31};
    assert_int_equal(dyn_model_arm_attachments(NULL, &p), DYN_MODEL_EINVAL);
    assert_int_equal(dyn_model_arm_attachments(&lm, NULL), DYN_MODEL_EINVAL);
    lm.rsac[1] = NAN;
    assert_int_equal(dyn_model_arm_attachments(&lm, &p), DYN_MODEL_EINVAL);
    lm.rsac[1] = 0;
    lm.pec_fraction = INFINITY;
    assert_int_equal(dyn_model_arm_attachments(&lm, &p), DYN_MODEL_EINVAL);
    lm.pec_fraction = 0.15;
    lm.upper_length = 0;
    assert_int_equal(dyn_model_arm_attachments(&lm, &p), DYN_MODEL_ERANGE);

    for (int c = 0; c < DYN_MODEL_NSTATUS; c++) assert_true(strlen(dyn_model_strerror(c)) > 0);
    assert_string_equal(dyn_model_strerror(DYN_MODEL_NSTATUS), "model: unknown status");
    assert_string_equal(dyn_model_strerror(-1), "model: unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cylinder),
        cmocka_unit_test(test_body_validation),
        cmocka_unit_test(test_muscle_validation),
        cmocka_unit_test(test_arm_conventions),
        cmocka_unit_test(test_arm_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
