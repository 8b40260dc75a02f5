/* test_cardan.c - Cardan decompositions, forward functions, unwrapping and angular
 * velocities of src/kin/cardan.c (MODEL.md 3).  Expected rotations come from the
 * axis-angle (Rodrigues) formula written here, not from the module's elementary matrices;
 * expected angular velocities from the closed form of central differences of a uniform
 * rotation. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "kin/cardan.h"

#define DEG (M_PI / 180.0)

/* Rodrigues: rotation by angle t about the unit axis a. */
static void axis_angle(const double a[3], double t, double R[9])
{
    double c = cos(t), s = sin(t), v = 1.0 - c;
    R[0] = c + v * a[0] * a[0];
    R[1] = v * a[0] * a[1] - s * a[2];
    R[2] = v * a[0] * a[2] + s * a[1];
    R[3] = v * a[1] * a[0] + s * a[2];
    R[4] = c + v * a[1] * a[1];
    R[5] = v * a[1] * a[2] - s * a[0];
    R[6] = v * a[2] * a[0] - s * a[1];
    R[7] = v * a[2] * a[1] + s * a[0];
    R[8] = c + v * a[2] * a[2];
}

static void mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += A[3 * r + k] * B[3 * k + c];
            T[3 * r + c] = s;
        }
    memcpy(C, T, sizeof T);
}

static const double EX[3] = {1, 0, 0}, EY[3] = {0, 1, 0}, EZ[3] = {0, 0, 1};

/* Intrinsic rotation of an existing frame P about its own axis k (0, 1, 2) by t, done as a
 * lab-frame rotation about that axis's lab direction: Rot(P e_k, t) P. */
static void turn_about_own(double P[9], int k, double t)
{
    const double a[3] = {P[k], P[3 + k], P[6 + k]};
    double Q[9];
    axis_angle(a, t, Q);
    mul(Q, P, P);
}

static void expect_mat(const double *A, const double *B, double tol)
{
    for (int k = 0; k < 9; k++)
        assert_true(fabs(A[k] - B[k]) <= tol);
}

/* Deterministic uniform numbers in [0, 1) (xorshift64*). */
static double urand(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < KIN_CARDAN_NSTATUS; s++) {
        const char *m = kin_cardan_strerror(s);
        assert_non_null(m);
        assert_true(strlen(m) > 5);
        assert_null(strstr(m, "unknown"));
    }
    assert_non_null(strstr(kin_cardan_strerror(-1), "unknown"));
    assert_non_null(strstr(kin_cardan_strerror(KIN_CARDAN_NSTATUS), "unknown"));
}

/* compose agrees with intrinsic axis-angle turns, and decompose inverts it, at random angles
 * whose middle angle stays at least 5 deg from lock. */
static void test_round_trip(void **state)
{
    (void)state;
    uint64_t s = 0x9e3779b97f4a7c15ULL;
    for (int seq = KIN_CARDAN_XYZ; seq <= KIN_CARDAN_YXZ; seq++) {
        int first = seq == KIN_CARDAN_XYZ ? 0 : 1, second = seq == KIN_CARDAN_XYZ ? 1 : 0;
        for (int trial = 0; trial < 500; trial++) {
            double q[3] = {(2 * urand(&s) - 1) * M_PI * 0.999,
                           (2 * urand(&s) - 1) * 85.0 * DEG,
                           (2 * urand(&s) - 1) * M_PI * 0.999};
            double R[9], E[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, back[3];
            turn_about_own(E, first, q[0]);
            turn_about_own(E, second, q[1]);
            turn_about_own(E, 2, q[2]);
            assert_int_equal(kin_cardan_compose(seq, q, R), KIN_CARDAN_OK);
            expect_mat(R, E, 1e-13);
            assert_int_equal(kin_cardan_decompose(seq, R, KIN_CARDAN_LOCK_COS_DEFAULT, back),
                             KIN_CARDAN_OK);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(back[k] - q[k]) < 1e-11);
        }
    }
}

static void test_gimbal(void **state)
{
    (void)state;
    for (int seq = KIN_CARDAN_XYZ; seq <= KIN_CARDAN_YXZ; seq++) {
        for (int sign = -1; sign <= 1; sign += 2) {
            double R[9], R2[9], q[3];
            /* Exactly at lock: status, and the returned angles still rebuild R. */
            const double at[3] = {0.4137, sign * M_PI / 2, -1.2291};
            assert_int_equal(kin_cardan_compose(seq, at, R), KIN_CARDAN_OK);
            assert_int_equal(kin_cardan_decompose(seq, R, 1e-3, q), KIN_CARDAN_EGIMBAL);
            assert_true(fabs(q[1] - at[1]) < 1e-7);
            assert_true(q[2] == 0.0);
            assert_int_equal(kin_cardan_compose(seq, q, R2), KIN_CARDAN_OK);
            expect_mat(R, R2, 1e-9);
            /* Within the tolerance (cos = 5e-4 < 1e-3): locked. */
            const double near[3] = {0.4137, sign * (M_PI / 2 - 5e-4), -1.2291};
            assert_int_equal(kin_cardan_compose(seq, near, R), KIN_CARDAN_OK);
            assert_int_equal(kin_cardan_decompose(seq, R, 1e-3, q), KIN_CARDAN_EGIMBAL);
            /* Just outside it (cos = 2e-3): a normal, accurate decomposition. */
            const double out[3] = {0.4137, sign * (M_PI / 2 - 2e-3), -1.2291};
            assert_int_equal(kin_cardan_compose(seq, out, R), KIN_CARDAN_OK);
            assert_int_equal(kin_cardan_decompose(seq, R, 1e-3, q), KIN_CARDAN_OK);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(q[k] - out[k]) < 1e-9);
        }
    }
}

static void test_bad_input(void **state)
{
    (void)state;
    double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, q[3] = {0.1, 0.2, 0.3}, ang[3], M[9];
    const double dir[3] = {1, 0, 0};
    assert_int_equal(kin_cardan_compose(7, q, R), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_compose(KIN_CARDAN_XYZ, NULL, R), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_compose(KIN_CARDAN_XYZ, q, NULL), KIN_CARDAN_EARG);
    const double qn[3] = {0.1, NAN, 0.3};
    assert_int_equal(kin_cardan_compose(KIN_CARDAN_XYZ, qn, R), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_decompose(-1, R, 1e-3, q), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_XYZ, R, -1.0, q), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_XYZ, R, NAN, q), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_XYZ, NULL, 1e-3, q), KIN_CARDAN_EARG);
    const double scaled[9] = {1.01, 0, 0, 0, 1.01, 0, 0, 0, 1.01};
    const double reflect[9] = {1, 0, 0, 0, -1, 0, 0, 0, 1};
    const double shear[9] = {1, 0.01, 0, 0, 1, 0, 0, 0, 1};
    const double nanm[9] = {1, 0, 0, 0, 1, 0, 0, 0, NAN};
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_YXZ, scaled, 1e-3, q), KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_YXZ, reflect, 1e-3, q),
                     KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_YXZ, shear, 1e-3, q), KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_decompose(KIN_CARDAN_YXZ, nanm, 1e-3, q), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_gh(reflect, R, 1e-3, ang), KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_gh(R, reflect, 1e-3, ang), KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_gh(R, R, 1e-3, NULL), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_wrist(NULL, R, 1e-3, ang), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_gh_matrix(R, NULL, M), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_gh_matrix(nanm, q, M), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_wrist_matrix(R, qn, M), KIN_CARDAN_ENAN);
    double flex;
    assert_int_equal(kin_cardan_elbow(R, R, NULL, NULL), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_elbow(shear, R, &flex, NULL), KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_elbow(R, nanm, &flex, NULL), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_elbow_matrix(R, NAN, M), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_elbow_matrix(NULL, 0.3, M), KIN_CARDAN_EARG);
    /* Trunk: heading errors and bad matrices. */
    const double up[3] = {1e-5, 0, 2.0}, zero[3] = {0, 0, 0}, dnan[3] = {NAN, 0, 0};
    double H[9];
    assert_int_equal(kin_cardan_heading(up, H), KIN_CARDAN_EHEADING);
    assert_int_equal(kin_cardan_heading(zero, H), KIN_CARDAN_EHEADING);
    assert_int_equal(kin_cardan_heading(dnan, H), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_heading(NULL, H), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_trunk(R, up, 1e-3, ang), KIN_CARDAN_EHEADING);
    assert_int_equal(kin_cardan_trunk(scaled, dir, 1e-3, ang), KIN_CARDAN_ENOTROT);
    assert_int_equal(kin_cardan_trunk(R, dir, -2.0, ang), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_trunk(NULL, dir, 1e-3, ang), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_trunk_matrix(q, zero, R), KIN_CARDAN_EHEADING);
    assert_int_equal(kin_cardan_trunk_matrix(qn, dir, R), KIN_CARDAN_ENAN);
    assert_int_equal(kin_cardan_trunk_matrix(NULL, dir, R), KIN_CARDAN_EARG);
}

/* The heading frame of a direction at 33.7 deg, given with a vertical part and not unit. */
static void test_heading(void **state)
{
    (void)state;
    double t = 33.7 * DEG, H[9], E[9];
    const double d[3] = {2.5 * cos(t), 2.5 * sin(t), -0.8};
    assert_int_equal(kin_cardan_heading(d, H), KIN_CARDAN_OK);
    axis_angle(EZ, t, E);
    expect_mat(H, E, 1e-14);
}

/* Clinical angles: each forward function equals the intrinsic turns with the MODEL.md signs,
 * and each decomposition inverts it, under a random parent orientation. */
static void test_clinical_round_trip(void **state)
{
    (void)state;
    uint64_t s = 12345;
    for (int trial = 0; trial < 200; trial++) {
        double P[9], axis[3] = {urand(&s) - 0.5, urand(&s) - 0.5, urand(&s) - 0.5};
        double na = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
        for (int k = 0; k < 3; k++)
            axis[k] /= na;
        axis_angle(axis, 3.0 * urand(&s), P);
        double a[3] = {(2 * urand(&s) - 1) * 3.0, (2 * urand(&s) - 1) * 1.4,
                       (2 * urand(&s) - 1) * 3.0};
        double C[9], E[9], back[3];

        /* GH: R_H = R_T Rx(-abd) Ry(hz) Rz(ax). */
        memcpy(E, P, sizeof E);
        turn_about_own(E, 0, -a[0]);
        turn_about_own(E, 1, a[1]);
        turn_about_own(E, 2, a[2]);
        assert_int_equal(kin_cardan_gh_matrix(P, a, C), KIN_CARDAN_OK);
        expect_mat(C, E, 1e-13);
        assert_int_equal(kin_cardan_gh(P, E, 1e-3, back), KIN_CARDAN_OK);
        for (int k = 0; k < 3; k++)
            assert_true(fabs(back[k] - a[k]) < 1e-10);

        /* Wrist: R_W = R_F Ry(-wflex) Rx(dev) Rz(pron). */
        memcpy(E, P, sizeof E);
        turn_about_own(E, 1, -a[0]);
        turn_about_own(E, 0, a[1]);
        turn_about_own(E, 2, a[2]);
        assert_int_equal(kin_cardan_wrist_matrix(P, a, C), KIN_CARDAN_OK);
        expect_mat(C, E, 1e-13);
        assert_int_equal(kin_cardan_wrist(P, E, 1e-3, back), KIN_CARDAN_OK);
        for (int k = 0; k < 3; k++)
            assert_true(fabs(back[k] - a[k]) < 1e-10);

        /* Elbow: R_F = R_H Ry(-flex). */
        memcpy(E, P, sizeof E);
        turn_about_own(E, 1, -a[0]);
        assert_int_equal(kin_cardan_elbow_matrix(P, a[0], C), KIN_CARDAN_OK);
        expect_mat(C, E, 1e-13);
        double flex, oop;
        assert_int_equal(kin_cardan_elbow(P, E, &flex, &oop), KIN_CARDAN_OK);
        assert_true(fabs(flex - a[0]) < 1e-10);
        assert_true(fabs(oop) < 1e-12);

        /* Trunk: R_T = H Ry(tilt) Rx(-lean) Rz(rot) with a heading of -121.4 deg. */
        double hd = -121.4 * DEG;
        const double dir[3] = {cos(hd), sin(hd), 0.0};
        axis_angle(EZ, hd, E);
        turn_about_own(E, 1, a[0]);
        turn_about_own(E, 0, -a[1]);
        turn_about_own(E, 2, a[2]);
        assert_int_equal(kin_cardan_trunk_matrix(a, dir, C), KIN_CARDAN_OK);
        expect_mat(C, E, 1e-13);
        assert_int_equal(kin_cardan_trunk(E, dir, 1e-3, back), KIN_CARDAN_OK);
        for (int k = 0; k < 3; k++)
            assert_true(fabs(back[k] - a[k]) < 1e-10);
    }
}

/* A forearm turned out of the hinge plane by a carrying angle: flexion is the in-plane angle
 * and out_of_plane the departure, by the closed forms of Rx(g) Ry(-f) e_z. */
static void test_elbow_out_of_plane(void **state)
{
    (void)state;
    double P[9], F[9];
    axis_angle(EY, 0.37, P);
    double g = 0.1234, f = 1.87;
    memcpy(F, P, sizeof F);
    turn_about_own(F, 0, g);
    turn_about_own(F, 1, -f);
    double flex, oop;
    assert_int_equal(kin_cardan_elbow(P, F, &flex, &oop), KIN_CARDAN_OK);
    assert_true(fabs(flex - atan2(sin(f), cos(g) * cos(f))) < 1e-12);
    assert_true(fabs(oop - asin(-sin(g) * cos(f))) < 1e-12);
    /* A forearm turned onto the hinge axis has no flexion. */
    memcpy(F, P, sizeof F);
    turn_about_own(F, 0, M_PI / 2 - 1e-4);
    assert_int_equal(kin_cardan_elbow(P, F, &flex, &oop), KIN_CARDAN_EGIMBAL);
    assert_true(fabs(oop + (M_PI / 2 - 1e-4)) < 1e-9);
    memcpy(F, P, sizeof F);
    turn_about_own(F, 0, M_PI / 2 - 2e-3);
    assert_int_equal(kin_cardan_elbow(P, F, &flex, NULL), KIN_CARDAN_OK);
    /* The gimbal status propagates through the clinical wrappers. */
    double E[9], ang[3];
    memcpy(E, P, sizeof E);
    turn_about_own(E, 0, -0.5);
    turn_about_own(E, 1, M_PI / 2);
    assert_int_equal(kin_cardan_gh(P, E, 1e-3, ang), KIN_CARDAN_EGIMBAL);
    memcpy(E, P, sizeof E);
    turn_about_own(E, 1, -0.5);
    turn_about_own(E, 0, -M_PI / 2);
    assert_int_equal(kin_cardan_wrist(P, E, 1e-3, ang), KIN_CARDAN_EGIMBAL);
    const double dir[3] = {0, 1, 0};
    axis_angle(EZ, M_PI / 2, E);
    turn_about_own(E, 0, M_PI / 2);
    assert_int_equal(kin_cardan_trunk(E, dir, 1e-3, ang), KIN_CARDAN_EGIMBAL);
    assert_true(fabs(ang[1] + M_PI / 2) < 1e-9);
}

static void test_unwrap(void **state)
{
    (void)state;
    enum { N = 400 };
    double truth[N], a[N];
    for (int i = 0; i < N; i++) {
        /* Several turns in both directions, and a drift of 0.25 rad per sample. */
        truth[i] = 7.3 * sin(0.031 * i) + 0.25 * i - 1.1;
        a[i] = atan2(sin(truth[i]), cos(truth[i]));
    }
    for (int i = 1; i < N; i++)
        assert_true(fabs(truth[i] - truth[i - 1]) < M_PI);
    /* Start on the same branch as truth[0]. */
    assert_int_equal(kin_cardan_unwrap(a, N), KIN_CARDAN_OK);
    for (int i = 0; i < N; i++)
        assert_true(fabs(a[i] - truth[i]) < 1e-12);
    /* NaN-aware: gaps stay NaN, the next sample joins the last finite one. */
    for (int i = 0; i < N; i++)
        a[i] = atan2(sin(truth[i]), cos(truth[i]));
    a[0] = NAN;
    a[50] = a[51] = NAN;
    a[N - 1] = NAN;
    assert_int_equal(kin_cardan_unwrap(a, N), KIN_CARDAN_OK);
    double shift = a[1] - truth[1];
    assert_true(fabs(shift - 2 * M_PI * round(shift / (2 * M_PI))) < 1e-12);
    for (int i = 1; i < N - 1; i++) {
        if (i == 50 || i == 51) {
            assert_true(isnan(a[i]));
            continue;
        }
        assert_true(fabs(a[i] - truth[i] - shift) < 1e-12);
    }
    assert_true(isnan(a[0]) && isnan(a[N - 1]));
    assert_int_equal(kin_cardan_unwrap(NULL, 0), KIN_CARDAN_OK);
    assert_int_equal(kin_cardan_unwrap(NULL, 3), KIN_CARDAN_EARG);
}

/* Uniform rotation at w about a fixed axis a: R(t) = Rot(a, w t) R0.  Central differences
 * give omega_lab = a sin(w h) / h exactly and the second-order one-sided ones
 * a (4 sin(w h) - sin(2 w h)) / (2 h); omega_body = R^T omega_lab. */
static void test_omega_uniform(void **state)
{
    (void)state;
    enum { N = 40 };
    double a[3] = {0.3, -0.5, 0.8124}, R0[9], R[N * 9], wb[N * 3], wl[N * 3];
    double na = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int k = 0; k < 3; k++)
        a[k] /= na;
    axis_angle(EX, 0.71, R0);
    const double w = 104.7, h = 0.004; /* 6000 deg/s at 250 Hz */
    for (int i = 0; i < N; i++) {
        double Q[9];
        axis_angle(a, w * h * i, Q);
        mul(Q, R0, R + 9 * i);
    }
    size_t nn = 99;
    assert_int_equal(kin_cardan_omega(R, N, h, wb, wl, &nn), KIN_CARDAN_OK);
    assert_int_equal(nn, 0);
    double central = sin(w * h) / h, side = (4 * sin(w * h) - sin(2 * w * h)) / (2 * h);
    for (int i = 0; i < N; i++) {
        double mag = (i == 0 || i == N - 1) ? side : central;
        for (int k = 0; k < 3; k++)
            assert_true(fabs(wl[3 * i + k] - mag * a[k]) < 1e-9);
        const double *Ri = R + 9 * i;
        for (int k = 0; k < 3; k++) {
            double e = (Ri[k] * a[0] + Ri[3 + k] * a[1] + Ri[6 + k] * a[2]) * mag;
            assert_true(fabs(wb[3 * i + k] - e) < 1e-9);
        }
    }
    /* Gaps: an isolated finite frame has no stencil; frames beside a gap use one-sided
     * differences; only the body output may be asked for. */
    R[9 * 10 + 4] = NAN;
    R[9 * 12] = NAN;
    R[9 * 20] = NAN;
    assert_int_equal(kin_cardan_omega(R, N, h, wb, NULL, &nn), KIN_CARDAN_OK);
    assert_int_equal(nn, 4); /* frames 10, 11 (isolated), 12, 20 */
    assert_true(isnan(wb[3 * 11]) && isnan(wb[3 * 10 + 2]) && isnan(wb[3 * 20 + 1]));
    for (int k = 0; k < 3; k++) {
        const double *Ri = R + 9 * 21;
        double e = (Ri[k] * a[0] + Ri[3 + k] * a[1] + Ri[6 + k] * a[2]) * side;
        assert_true(fabs(wb[3 * 21 + k] - e) < 1e-9);
        Ri = R + 9 * 19;
        e = (Ri[k] * a[0] + Ri[3 + k] * a[1] + Ri[6 + k] * a[2]) * side;
        assert_true(fabs(wb[3 * 19 + k] - e) < 1e-9);
    }
    assert_int_equal(kin_cardan_omega(R, 2, h, wb, wl, NULL), KIN_CARDAN_ESHORT);
    assert_int_equal(kin_cardan_omega(R, N, 0.0, wb, wl, NULL), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_omega(R, N, NAN, wb, wl, NULL), KIN_CARDAN_EARG);
    assert_int_equal(kin_cardan_omega(NULL, N, h, wb, wl, NULL), KIN_CARDAN_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_gimbal),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_heading),
        cmocka_unit_test(test_clinical_round_trip),
        cmocka_unit_test(test_elbow_out_of_plane),
        cmocka_unit_test(test_unwrap),
        cmocka_unit_test(test_omega_uniform),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
