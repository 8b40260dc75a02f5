/* test_segpose.c - segment frames from segment poses (src/kin/segpose.c).
 *
 * Expected values are closed forms written here: elementary rotations composed by hand, the
 * hinge frame's flexion as the angle between two vectors, lengths of known offsets, and the
 * map texts' expected labels. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "kin/cardan.h"
#include "kin/frames.h"
#include "kin/segpose.h"
#include "kin_testutil.h"

#define DEG (3.14159265358979323846 / 180.0)

static void rot_y(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

static void rot_z(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}

static void mat_mul(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            C[3 * i + j] = 0;
            for (int k = 0; k < 3; k++)
                C[3 * i + j] += A[3 * i + k] * B[3 * k + j];
        }
}

/* The 013 layout of a frame: x, y, z axes then origin. */
static void to_pose(const double R[9], const double o[3], double pose[12])
{
    for (int a = 0; a < 3; a++)
        for (int r = 0; r < 3; r++)
            pose[3 * a + r] = R[3 * r + a];
    for (int r = 0; r < 3; r++)
        pose[9 + r] = o[r];
}

static void test_frame_and_axes(void **state)
{
    (void)state;
    double R[9], o[3] = {0.125, -0.5, 1.375}, pose[12];
    rot_z(37 * DEG, R);
    to_pose(R, o, pose);
    kin_frames_frame f;
    assert_int_equal(kin_segpose_frame(pose, KIN_SEGPOSE_AXES_MODEL, &f), KIN_SEGPOSE_OK);
    for (int k = 0; k < 9; k++)
        KT_NEAR(f.R[k], R[k], 1e-15);
    for (int k = 0; k < 3; k++)
        KT_NEAR(f.o[k], o[k], 0);
    /* x right / y anterior / z proximal: model x = pose y, model y = -pose x. */
    assert_int_equal(kin_segpose_frame(pose, KIN_SEGPOSE_AXES_XRIGHT_YANT_ZPROX, &f), KIN_SEGPOSE_OK);
    for (int r = 0; r < 3; r++) {
        KT_NEAR(f.R[3 * r], R[3 * r + 1], 1e-15);
        KT_NEAR(f.R[3 * r + 1], -R[3 * r], 1e-15);
        KT_NEAR(f.R[3 * r + 2], R[3 * r + 2], 1e-15);
    }
    pose[4] = NAN;
    assert_int_equal(kin_segpose_frame(pose, KIN_SEGPOSE_AXES_MODEL, &f), KIN_SEGPOSE_ENAN);
    assert_int_equal(kin_segpose_frame(NULL, KIN_SEGPOSE_AXES_MODEL, &f), KIN_SEGPOSE_EARG);
}

static void test_points_round_trip(void **state)
{
    (void)state;
    double A[9], B[9], R[9];
    rot_y(-23 * DEG, A);
    rot_z(71 * DEG, B);
    mat_mul(A, B, R);
    kin_frames_frame f = {{0.3, 0.2, 1.1}, {0}}, g;
    memcpy(f.R, R, sizeof R);
    double pts[12];
    kin_segpose_points(&f, pts);
    for (int k = 0; k < 3; k++)
        KT_NEAR(pts[3 + k], f.o[k] + R[3 * k], 1e-15);
    assert_int_equal(kin_segpose_from_points(pts, 0, &g), KIN_SEGPOSE_OK);
    for (int k = 0; k < 9; k++)
        KT_NEAR(g.R[k], R[k], 1e-14);
    /* Mirrored points (lab Y -> -Y) give M R M. */
    for (int p = 0; p < 4; p++)
        pts[3 * p + 1] = -pts[3 * p + 1];
    assert_int_equal(kin_segpose_from_points(pts, 1, &g), KIN_SEGPOSE_OK);
    const double M[3] = {1, -1, 1};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            KT_NEAR(g.R[3 * r + c], M[r] * R[3 * r + c] * M[c], 1e-14);
    /* A perturbed y tip is re-orthogonalised against z. */
    kin_segpose_points(&f, pts);
    pts[6] += 0.01;
    assert_int_equal(kin_segpose_from_points(pts, 0, &g), KIN_SEGPOSE_OK);
    double d = g.R[1] * g.R[2] + g.R[4] * g.R[5] + g.R[7] * g.R[8];
    KT_NEAR(d, 0, 1e-15);
    /* Collapsed or missing points. */
    kin_segpose_points(&f, pts);
    memcpy(&pts[9], pts, 3 * sizeof(double));
    assert_int_equal(kin_segpose_from_points(pts, 0, &g), KIN_SEGPOSE_EDEGEN);
    pts[0] = NAN;
    assert_int_equal(kin_segpose_from_points(pts, 0, &g), KIN_SEGPOSE_ENAN);
}

static void test_segments(void **state)
{
    (void)state;
    /* Humerus hanging along -Z with identity axes; the wrist 0.25 m away at 50 deg of
     * flexion about y_h (forward), and a forearm pose carrying a pronation of its own. */
    kin_frames_frame T = {{0, 0, 1.4}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    kin_frames_frame H = {{0, -0.2, 1.4}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    kin_frames_frame F = {{0, -0.2, 1.1}, {0}};
    rot_z(40 * DEG, F.R);
    const double flex = 50 * DEG;
    kin_frames_frame W = {{0.25 * sin(flex), -0.2, 1.1 - 0.25 * cos(flex)}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    kin_frames_segments seg;
    assert_int_equal(kin_segpose_segments(&T, &H, &F, &W, 1e-4, &seg), KIN_SEGPOSE_OK);
    KT_NEAR(seg.ejc[2], 1.1, 0);
    KT_NEAR(seg.wjc[0], 0.25 * sin(flex), 0);
    double f_out;
    assert_int_equal(kin_cardan_elbow(seg.humerus.R, seg.forearm.R, &f_out, NULL), 0);
    KT_NEAR(f_out, flex, 1e-12);
    /* The forearm's y is the humerus's y (no pronation of its own). */
    KT_NEAR(seg.forearm.R[4], 1, 1e-12);
    /* Coincident EJC and WJC. */
    kin_frames_frame W2 = W;
    memcpy(W2.o, F.o, sizeof W2.o);
    assert_int_equal(kin_segpose_segments(&T, &H, &F, &W2, 1e-4, &seg), KIN_SEGPOSE_EDEGEN);
    assert_int_equal(kin_segpose_segments(&T, &H, &F, &W, 0, &seg), KIN_SEGPOSE_EARG);

    /* Lengths: L4 = 0.3, L5 = 0.25; L1 from the pelvis 0.45 m below the GHJC along Z_T. */
    kin_frames_segments s2[3];
    unsigned char valid[3] = {1, 0, 1};
    double pelvis[9] = {0, -0.2, 0.95, NAN, NAN, NAN, 0, -0.2, 0.95};
    assert_int_equal(kin_segpose_segments(&T, &H, &F, &W, 1e-4, &s2[0]), KIN_SEGPOSE_OK);
    s2[1] = s2[2] = s2[0];
    kin_segpose_dims d = {0.5, 0.11, 0.036, 0.027, 0.19};
    double L[8];
    assert_int_equal(kin_segpose_lengths(s2, valid, pelvis, 3, &d, L), KIN_SEGPOSE_OK);
    KT_NEAR(L[0], 0.45, 1e-12);
    KT_NEAR(L[1], 0.11, 0);
    KT_NEAR(L[2], 0.036, 0);
    KT_NEAR(L[3], 0.3, 1e-12);
    KT_NEAR(L[4], 0.25, 1e-12);
    KT_NEAR(L[5], 0.027, 0);
    KT_NEAR(L[6], 0.19, 0);
    KT_NEAR(L[7], 0.027, 0);
    assert_int_equal(kin_segpose_lengths(s2, valid, NULL, 3, &d, L), KIN_SEGPOSE_OK);
    KT_NEAR(L[0], 0.5, 0);
    unsigned char none[3] = {0, 0, 0};
    assert_int_equal(kin_segpose_lengths(s2, none, NULL, 3, &d, L), KIN_SEGPOSE_EDEGEN);
}

static void test_map(void **state)
{
    (void)state;
    kin_segpose_map m;
    char why[200];
    assert_int_equal(kin_segpose_map_parse("theia", "model", &m, why, sizeof why), KIN_SEGPOSE_OK);
    assert_string_equal(m.label[KIN_SEGPOSE_TRUNK], "torso_4X4");
    assert_string_equal(m.label[KIN_SEGPOSE_R_UPPER_ARM], "r_uarm_4X4");
    assert_string_equal(m.label[KIN_SEGPOSE_R_FOREARM], "r_larm_4X4");
    assert_string_equal(m.label[KIN_SEGPOSE_R_HAND], "r_hand_4X4");
    assert_string_equal(m.label[KIN_SEGPOSE_L_HAND], "l_hand_4X4");
    assert_string_equal(m.label[KIN_SEGPOSE_L_TOES], "l_toes_4X4");
    assert_int_equal(m.axes, KIN_SEGPOSE_AXES_MODEL);
    assert_int_equal(kin_segpose_map_parse(" trunk = Thorax ; r_upper_arm=RUA;r_forearm=RFA; r_hand=RHD;;", "xright_yanterior_zproximal",
                                           &m, why, sizeof why),
                     KIN_SEGPOSE_OK);
    assert_string_equal(m.label[KIN_SEGPOSE_TRUNK], "Thorax");
    assert_string_equal(m.label[KIN_SEGPOSE_R_UPPER_ARM], "RUA");
    assert_string_equal(m.label[KIN_SEGPOSE_R_HAND], "RHD");
    assert_string_equal(m.label[KIN_SEGPOSE_PELVIS], "");
    assert_int_equal(m.axes, KIN_SEGPOSE_AXES_XRIGHT_YANT_ZPROX);
    assert_int_equal(kin_segpose_map_parse("torso=A", "model", &m, why, sizeof why), KIN_SEGPOSE_EMAP);
    assert_non_null(strstr(why, "torso=A"));
    assert_int_equal(kin_segpose_map_parse("trunk", "model", &m, why, sizeof why), KIN_SEGPOSE_EMAP);
    assert_int_equal(kin_segpose_map_parse("trunk=", "model", &m, why, sizeof why), KIN_SEGPOSE_EMAP);
    assert_int_equal(kin_segpose_map_parse("theia", "sideways", &m, why, sizeof why), KIN_SEGPOSE_EMAP);
    assert_non_null(strstr(why, "sideways"));
    assert_int_equal(kin_segpose_map_parse(NULL, "model", &m, why, sizeof why), KIN_SEGPOSE_EARG);
    assert_string_equal(kin_segpose_segment_name(KIN_SEGPOSE_R_FOREARM), "r_forearm");
    assert_null(kin_segpose_segment_name(KIN_SEGPOSE_N));
    for (int k = 0; k < KIN_SEGPOSE_NSTATUS; k++)
        assert_true(strlen(kin_segpose_strerror(k)) > 0);
    assert_string_equal(kin_segpose_strerror(-1), "unknown segment-pose status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frame_and_axes),
        cmocka_unit_test(test_points_round_trip),
        cmocka_unit_test(test_segments),
        cmocka_unit_test(test_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
