/* test_lower.c - src/kin/lower.c: the pelvis frame from markers placed by a known rotation,
 * stride length and angle from hand-computed geometry, the lab ground reaction force of
 * plates of C3D types 1-4 (a plate turned upside down under the lab, storing the force on
 * the plate; its channels made from a known lab force by the inverse of the documented
 * rules), and the peaks of a force given in closed form. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "kin/lower.h"
#include "kin_testutil.h"

#define PI 3.14159265358979323846

static void rotz(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    const double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}

static void roty(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    const double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

static void mul(const double A[9], const double B[9], double C[9])
{
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            C[3 * r + k] = A[3 * r] * B[k] + A[3 * r + 1] * B[3 + k] + A[3 * r + 2] * B[6 + k];
}

static void place(const double o[3], const double R[9], const double v[3], double p[3])
{
    for (int r = 0; r < 3; r++)
        p[r] = o[r] + R[3 * r] * v[0] + R[3 * r + 1] * v[1] + R[3 * r + 2] * v[2];
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < KIN_LOWER_NSTATUS; s++)
        assert_null(strstr(kin_lower_strerror(s), "unknown"));
    assert_non_null(strstr(kin_lower_strerror(KIN_LOWER_NSTATUS), "unknown"));
    assert_non_null(strstr(kin_lower_strerror(-1), "unknown"));
}

/* ASIS 0.24 m apart, PSIS 0.09 m apart and 0.16 m straight behind: in the pelvis's
 * own axes the frame is the identity; turned by Q and moved, it is (mid-ASIS, Q). */
static void test_pelvis(void **state)
{
    (void)state;
    double A[9], B[9], Q[9];
    rotz(0.7312, A);
    roty(0.2217, B);
    mul(A, B, Q);
    const double o[3] = {0.314, -0.522, 0.981};
    const double la[3] = {0, 0.12, 0}, ra[3] = {0, -0.12, 0}, lp[3] = {-0.16, 0.045, 0.0},
                 rp[3] = {-0.16, -0.045, 0.0};
    double LA[3], RA[3], LP[3], RP[3];
    place(o, Q, la, LA);
    place(o, Q, ra, RA);
    place(o, Q, lp, LP);
    place(o, Q, rp, RP);
    kin_frames_frame p;
    assert_int_equal(kin_lower_pelvis(LA, RA, LP, RP, NULL, &p), KIN_LOWER_OK);
    for (int k = 0; k < 9; k++)
        KT_NEAR(p.R[k], Q[k], 1e-14);
    for (int k = 0; k < 3; k++)
        KT_NEAR(p.o[k], o[k], 1e-15);
    double bad[3] = {0, NAN, 0};
    assert_int_equal(kin_lower_pelvis(LA, bad, LP, RP, NULL, &p), KIN_LOWER_ENAN);
    assert_int_equal(kin_lower_pelvis(LA, LA, LP, RP, NULL, &p), KIN_LOWER_EGEOM);
    /* PSIS midpoint on the ASIS midpoint: no anterior direction. */
    double l2[3] = {0.314, 0.2, 0.981}, r2[3] = {0.314, 0.1, 0.981};
    assert_int_equal(kin_lower_pelvis(l2, r2, l2, r2, NULL, &p), KIN_LOWER_EGEOM);
    assert_int_equal(kin_lower_pelvis(NULL, RA, LP, RP, NULL, &p), KIN_LOWER_EARG);
}

/* Throw along (cos 30, sin 30): a lead ankle 1.50 m ahead of the rear one and 0.20 m toward
 * the throwing-arm side (-v) gives length 1.50 and angle atan2(0.20, 1.50). */
static void test_stride(void **state)
{
    (void)state;
    const double a = PI / 6, u[3] = {cos(a), sin(a), 0}, v[3] = {-sin(a), cos(a), 0};
    const double throw_dir[3] = {2 * cos(a), 2 * sin(a), 0.4};
    const double rear[3] = {0.11, -0.07, 0.08};
    double lead[3];
    for (int k = 0; k < 3; k++)
        lead[k] = rear[k] + 1.50 * u[k] - 0.20 * v[k];
    lead[2] = 0.05;
    double len, ang;
    assert_int_equal(kin_lower_stride(rear, lead, throw_dir, &len, &ang), KIN_LOWER_OK);
    KT_NEAR(len, 1.50, 1e-14);
    KT_NEAR(ang, atan2(0.20, 1.50), 1e-14);
    const double up[3] = {0, 0, 1};
    assert_int_equal(kin_lower_stride(rear, lead, up, &len, &ang), KIN_LOWER_EARG);
    double bad[3] = {NAN, 0, 0};
    assert_int_equal(kin_lower_stride(rear, bad, throw_dir, &len, &ang), KIN_LOWER_ENAN);
}

/* The plate: 0.6 x 0.4 m, its x axis along lab -X, y along lab +Y, so z points down; it
 * stores the force on the plate (minus the force on the foot).  Lab force on the foot
 * G(i) = (130 sin, -45 cos, 700 + 300 sin) of the sample's phase. */
enum { NS = 64 };

static void lab_force(size_t i, double G[3])
{
    double t = 2 * PI * (double)i / NS;
    G[0] = 130 * sin(t);
    G[1] = -45 * cos(t);
    G[2] = 700 + 300 * sin(t);
}

static void test_plate_types(void **state)
{
    (void)state;
    /* Corner 1 in the plate's +x +y quadrant: lab (-X, +Y). */
    const double corners[12] = {0.9, 0.5, 0, 1.5, 0.5, 0, 1.5, 0.1, 0, 0.9, 0.1, 0};
    static double ch[8][NS], grf[3 * NS];
    const double cal_short[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const double *cp[8];
    for (int c = 0; c < 8; c++)
        cp[c] = ch[c];
    for (int type = 1; type <= 4; type++) {
        /* A type 4 calibration: F rows mix the raw channels (rows 3-5 are moments). */
        double cal[36] = {0};
        for (int r = 0; r < 6; r++)
            cal[6 * r + r] = 1.0 + 0.1 * r;
        cal[0 * 6 + 1] = 0.05;
        cal[2 * 6 + 0] = -0.02;
        cal[1 * 6 + 5] = 0.01;
        for (size_t i = 0; i < NS; i++) {
            double G[3];
            lab_force(i, G);
            /* Force on the plate in its axes: plate x = -X, y = +Y, z = -Z. */
            double P[3] = {G[0], -G[1], G[2]};
            if (type == 3) {
                ch[0][i] = 0.3 * P[0];
                ch[1][i] = 0.7 * P[0];
                ch[2][i] = 0.45 * P[1];
                ch[3][i] = 0.55 * P[1];
                ch[4][i] = 0.1 * P[2];
                ch[5][i] = 0.2 * P[2];
                ch[6][i] = 0.3 * P[2];
                ch[7][i] = 0.4 * P[2];
            } else if (type == 4) {
                /* Moments raw 3-5 arbitrary; raw 0-2 solve rows 0-2 of cal for P, which is
                 * lower/upper triangular enough to solve by hand: row 2 uses raw0, raw2. */
                double m[3] = {11.0 * sin(0.3 * (double)i), -4.0, 2.5};
                ch[3][i] = m[0];
                ch[4][i] = m[1];
                ch[5][i] = m[2];
                /* row1: 1.1 raw1 + 0.01 raw5 = P1 */
                double raw1 = (P[1] - 0.01 * m[2]) / 1.1;
                /* row0: raw0 + 0.05 raw1 = P0 */
                double raw0 = P[0] - 0.05 * raw1;
                /* row2: -0.02 raw0 + 1.2 raw2 = P2 */
                double raw2 = (P[2] + 0.02 * raw0) / 1.2;
                ch[0][i] = raw0;
                ch[1][i] = raw1;
                ch[2][i] = raw2;
            } else {
                ch[0][i] = P[0];
                ch[1][i] = P[1];
                ch[2][i] = P[2];
                ch[3][i] = 0.01 * (double)i;
                ch[4][i] = -0.02;
                ch[5][i] = 3.0;
            }
        }
        size_t nch = type == 3 ? 8 : 6;
        assert_int_equal(kin_lower_plate_grf(type, cp, nch, NS, type == 4 ? cal : NULL, 36, corners, grf),
                         KIN_LOWER_OK);
        for (size_t i = 0; i < NS; i++) {
            double G[3];
            lab_force(i, G);
            for (int k = 0; k < 3; k++)
                KT_NEAR(grf[3 * i + (size_t)k], G[k], 1e-9);
        }
        if (type != 4)
            continue;
        /* The same matrix padded to 8 x 8, as a file whose largest plate has 8 channels
         * stores it; and as 3 force rows of 6 columns. */
        double pad[64] = {0};
        for (int r = 0; r < 6; r++)
            for (int c = 0; c < 6; c++)
                pad[8 * r + c] = cal[6 * r + c];
        assert_int_equal(kin_lower_plate_grf(4, cp, 6, NS, pad, 64, corners, grf), KIN_LOWER_OK);
        for (size_t i = 0; i < NS; i++) {
            double G[3];
            lab_force(i, G);
            for (int k = 0; k < 3; k++)
                KT_NEAR(grf[3 * i + (size_t)k], G[k], 1e-9);
        }
        assert_int_equal(kin_lower_plate_grf(4, cp, 6, NS, cal, 18, corners, grf), KIN_LOWER_OK);
        KT_NEAR(grf[2], 700 + 300 * sin(0.0), 1e-9);
    }
    /* The same channels stored as the force on the foot (the other convention) give the
     * same lab force. */
    for (int c = 0; c < 6; c++)
        for (size_t i = 0; i < NS; i++)
            ch[c][i] = -ch[c][i];
    assert_int_equal(kin_lower_plate_grf(2, cp, 6, NS, NULL, 0, corners, grf), KIN_LOWER_OK);
    /* ch holds type 4's raw channels now; type 2 reads rows 0-2 as F directly. */
    ch[3][0] = NAN;
    assert_int_equal(kin_lower_plate_grf(2, cp, 6, NS, NULL, 0, corners, grf), KIN_LOWER_OK);
    assert_true(isnan(grf[0]) && isnan(grf[2]));
    assert_true(isfinite(grf[3]));
    /* Row lengths of stored matrices. */
    assert_int_equal(kin_lower_cal_columns(64, 6), 8);
    assert_int_equal(kin_lower_cal_columns(36, 6), 6);
    assert_int_equal(kin_lower_cal_columns(18, 6), 6);
    assert_int_equal(kin_lower_cal_columns(16, 6), 0);
    assert_int_equal(kin_lower_cal_columns(10, 6), 0);
    assert_int_equal(kin_lower_cal_columns(36, 0), 0);
    /* Errors. */
    assert_int_equal(kin_lower_plate_grf(4, cp, 6, NS, cal_short, 16, corners, grf), KIN_LOWER_ECAL);
    assert_int_equal(kin_lower_plate_grf(5, cp, 6, NS, NULL, 0, corners, grf), KIN_LOWER_ETYPE);
    assert_int_equal(kin_lower_plate_grf(3, cp, 6, NS, NULL, 0, corners, grf), KIN_LOWER_ETYPE);
    assert_int_equal(kin_lower_plate_grf(4, cp, 6, NS, NULL, 0, corners, grf), KIN_LOWER_ECAL);
    const double flat[12] = {0};
    assert_int_equal(kin_lower_plate_grf(2, cp, 6, NS, NULL, 0, flat, grf), KIN_LOWER_EGEOM);
    assert_int_equal(kin_lower_plate_grf(2, cp, 6, 0, NULL, 0, corners, grf), KIN_LOWER_EARG);
    for (size_t i = 0; i < NS; i++)
        ch[0][i] = NAN;
    assert_int_equal(kin_lower_plate_grf(2, cp, 6, NS, NULL, 0, corners, grf), KIN_LOWER_EEMPTY);
}

/* Peaks of F(t) = (-B s^2, L s, W (1 + 2 s)), s = sin(pi t / T), on the lead foot with the
 * throw along +X: braking B, lateral L (glove side +Y), vertical 3 W, magnitude
 * sqrt(B^2 + L^2 + 9 W^2) at t = T / 2; the rate of force development against the largest
 * analytic d|F|/dt = F.F' / |F| over a fine grid (central differences: O(h^2) off).
 * The rear foot reads the same force with the signs of push-off and its own lateral side. */
static void test_grf_peaks(void **state)
{
    (void)state;
    enum { N = 501 };
    const double rate = 1000.0, T = 0.5, B = 420.0, L = 130.0, W = 800.0;
    static double F[3 * N];
    for (size_t i = 0; i < N; i++) {
        double s = sin(PI * ((double)i / rate) / T);
        F[3 * i] = -B * s * s;
        F[3 * i + 1] = L * s;
        F[3 * i + 2] = W * (1 + 2 * s);
    }
    const double X[3] = {1, 0, 0};
    kin_lower_peaks p;
    assert_int_equal(kin_lower_grf_peaks(F, N, rate, X, 1, &p), KIN_LOWER_OK);
    KT_NEAR(p.x_max, B, 1e-9);
    KT_NEAR(p.y_max, L, 1e-9);
    KT_NEAR(p.z_max, 3 * W, 1e-9);
    KT_NEAR(p.mag_max, sqrt(B * B + L * L + 9 * W * W), 1e-9);
    assert_int_equal(p.at_mag, 250);
    KT_NEAR(p.angle_at_mag, atan2(3 * W, B), 1e-12);
    double best = 0;
    for (size_t k = 0; k <= 200000; k++) {
        double t = T * (double)k / 200000.0, w = PI / T;
        double s = sin(w * t), c = cos(w * t);
        double f[3] = {-B * s * s, L * s, W * (1 + 2 * s)}, d[3] = {-2 * B * s * c * w, L * c * w, 2 * W * c * w};
        double m = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        best = fmax(best, (f[0] * d[0] + f[1] * d[1] + f[2] * d[2]) / m);
    }
    KT_NEAR(p.rfd_max, best, 1e-4 * best);
    assert_int_equal(kin_lower_grf_peaks(F, N, rate, X, 0, &p), KIN_LOWER_OK);
    KT_NEAR(p.x_max, 0.0, 1e-9);   /* never pushes toward the throw */
    KT_NEAR(p.y_max, 0.0, 1e-9);   /* -L s is largest at s = 0 */
    const double up[3] = {0, 0, 1};
    assert_int_equal(kin_lower_grf_peaks(F, N, rate, up, 1, &p), KIN_LOWER_EARG);
    assert_int_equal(kin_lower_grf_peaks(F, N, 0, X, 1, &p), KIN_LOWER_EARG);
    for (size_t i = 0; i < N; i++)
        F[3 * i] = NAN;
    assert_int_equal(kin_lower_grf_peaks(F, N, rate, X, 1, &p), KIN_LOWER_EEMPTY);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_pelvis),
        cmocka_unit_test(test_stride),
        cmocka_unit_test(test_plate_types),
        cmocka_unit_test(test_grf_peaks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
