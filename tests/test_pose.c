/* test_pose.c - the kinematics chain markers -> frames (src/kin/frames.c) -> clinical angles
 * and angular velocities (src/kin/cardan.c) on poses and motions whose markers this file
 * places by its own geometry (MODEL.md 1-3):
 * - hand-built poses (anatomical, abduction 90 deg, external rotation 90 and 170 deg, trunk
 *   lean 30 deg, elbow flexion 0.55 rad, set position) with the clinical signs of the table;
 * - the dissertation's worked example of an elbow angle of 0.55 rad;
 * - a synthesised pitch at 250 Hz (external rotation past -180 deg, internal-rotation
 *   velocity near 7,000 deg/s): angles to 1e-6 rad after unwrapping, segment angular
 *   velocities within the central-difference error bound;
 * - a left-handed pitcher (the right-hander reflected in the vertical plane of the throw):
 *   mirrored, it gives the right-hander's angles. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "kin/cardan.h"
#include "kin/frames.h"

#define DEG (M_PI / 180.0)
#define LOCK KIN_CARDAN_LOCK_COS_DEFAULT

static const double EZ[3] = {0, 0, 1};
static const double THROW_X[3] = {1, 0, 0};

/* ---- geometry written for the test ------------------------------------------------ */

static void axis_angle(const double a[3], double t, double R[9])
{
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double u[3] = {a[0] / n, a[1] / n, a[2] / n};
    double c = cos(t), s = sin(t), v = 1.0 - c;
    R[0] = c + v * u[0] * u[0];
    R[1] = v * u[0] * u[1] - s * u[2];
    R[2] = v * u[0] * u[2] + s * u[1];
    R[3] = v * u[1] * u[0] + s * u[2];
    R[4] = c + v * u[1] * u[1];
    R[5] = v * u[1] * u[2] - s * u[0];
    R[6] = v * u[2] * u[0] - s * u[1];
    R[7] = v * u[2] * u[1] + s * u[0];
    R[8] = c + v * u[2] * u[2];
}

static void mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            T[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
    memcpy(C, T, sizeof T);
}

/* Turns frame P about its own axis k by t; writes that axis (lab) to axis. */
static void turn(double P[9], int k, double t, double axis[3])
{
    const double a[3] = {P[k], P[3 + k], P[6 + k]};
    double Q[9];
    memcpy(axis, a, sizeof a);
    axis_angle(a, t, Q);
    mul(Q, P, P);
}

static void put(const double o[3], const double R[9], const double l[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = o[r] + R[3 * r] * l[0] + R[3 * r + 1] * l[1] + R[3 * r + 2] * l[2];
}

static void set3(double d[3], double x, double y, double z)
{
    d[0] = x, d[1] = y, d[2] = z;
}

/* ---- hand-built poses ----------------------------------------------------------- */

/* An upright trunk whose chest faces +X (the throw direction), GHJC 0.18 m to the right of
 * the sternum line at 1.40 m. */
static void upright_trunk(kin_frames_markers *m)
{
    set3(m->t10, -0.10, 0.0, 1.05);
    set3(m->c7, -0.10, 0.0, 1.45);
    set3(m->clav, 0.08, 0.0, 1.36);
    set3(m->strn, 0.10, 0.0, 1.15);
    set3(m->rsaa, 0.03, -0.19, 1.46);
    set3(m->rsac, 0.0, -0.20, 1.465);
    set3(m->rspc, -0.05, -0.17, 1.455);
}

struct angles {
    double trunk[3], gh[3], flex, wrist[3];
};

static void angles_of(const kin_frames_markers *m, const double ghjc[3], const double throw_dir[3],
                      struct angles *a)
{
    kin_frames_segments s;
    assert_int_equal(kin_frames_build(m, ghjc, NULL, &s), KIN_FRAMES_OK);
    assert_int_equal(kin_cardan_trunk(s.trunk.R, throw_dir, LOCK, a->trunk), KIN_CARDAN_OK);
    assert_int_equal(kin_cardan_gh(s.trunk.R, s.humerus.R, LOCK, a->gh), KIN_CARDAN_OK);
    double oop;
    assert_int_equal(kin_cardan_elbow(s.humerus.R, s.forearm.R, &a->flex, &oop),
                     KIN_CARDAN_OK);
    assert_true(fabs(oop) < 1e-12);
    assert_int_equal(kin_cardan_wrist(s.forearm.R, s.hand.R, LOCK, a->wrist), KIN_CARDAN_OK);
}

static void expect_angles(const struct angles *a, const double trunk[3], const double gh[3],
                          double flex, const double wrist[3])
{
    for (int k = 0; k < 3; k++) {
        assert_true(fabs(a->trunk[k] - trunk[k]) < 1e-9);
        assert_true(fabs(a->gh[k] - gh[k]) < 1e-9);
        assert_true(fabs(a->wrist[k] - wrist[k]) < 1e-9);
    }
    assert_true(fabs(a->flex - flex) < 1e-9);
}

static const double ZERO3[3] = {0, 0, 0};

/* Arm hanging, palm forward (thumb-side styloid lateral), fingers down. */
static void anatomical_arm(kin_frames_markers *m, double ghjc[3])
{
    set3(ghjc, 0.0, -0.18, 1.40);
    set3(m->relb, 0.0, -0.215, 1.11);
    set3(m->remp, 0.0, -0.145, 1.11);
    set3(m->rwra, 0.0, -0.205, 0.85);
    set3(m->rwrb, 0.0, -0.155, 0.85);
    set3(m->rfin, 0.0, -0.18, 0.76);
}

static void test_anatomical(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    upright_trunk(&m);
    anatomical_arm(&m, g);
    angles_of(&m, g, THROW_X, &a);
    expect_angles(&a, ZERO3, ZERO3, 0.0, ZERO3);
}

/* Arm straight out to the side (-Y), medial epicondyle down, hand in line. */
static void test_abduction_90(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    upright_trunk(&m);
    set3(g, 0.0, -0.18, 1.40);
    set3(m.relb, 0.0, -0.47, 1.435);
    set3(m.remp, 0.0, -0.47, 1.365);
    set3(m.rwra, 0.0, -0.73, 1.425);
    set3(m.rwrb, 0.0, -0.73, 1.375);
    set3(m.rfin, 0.0, -0.82, 1.40);
    angles_of(&m, g, THROW_X, &a);
    const double gh[3] = {M_PI / 2, 0, 0};
    expect_angles(&a, ZERO3, gh, 0.0, ZERO3);
}

/* Abducted 90 deg, elbow flexed 90 deg, forearm pointing straight up: 90 deg of external
 * rotation (clinical sign negative). */
static void test_external_rotation_90(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    upright_trunk(&m);
    set3(g, 0.0, -0.18, 1.40);
    set3(m.relb, -0.035, -0.47, 1.40);
    set3(m.remp, 0.035, -0.47, 1.40);
    set3(m.rwra, -0.025, -0.47, 1.66);
    set3(m.rwrb, 0.025, -0.47, 1.66);
    set3(m.rfin, 0.0, -0.47, 1.75);
    angles_of(&m, g, THROW_X, &a);
    const double gh[3] = {M_PI / 2, 0, -M_PI / 2};
    expect_angles(&a, ZERO3, gh, M_PI / 2, ZERO3);
}

/* Layback: the forearm turned 170 deg back from pointing forward, about the humerus (which
 * points along -Y): forearm along (cos 170, 0, sin 170) = back and a little up; the
 * epicondyle axis turned with it from -Z to (sin 170, 0, -cos 170). */
static void test_external_rotation_170(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    upright_trunk(&m);
    set3(g, 0.0, -0.18, 1.40);
    const double c = cos(170 * DEG), s = sin(170 * DEG);
    const double e[3] = {0.0, -0.47, 1.40};
    const double u[3] = {c, 0.0, s};   /* forearm direction, elbow to wrist */
    const double y[3] = {s, 0.0, -c};  /* lateral to medial epicondyle */
    double w[3];
    for (int k = 0; k < 3; k++) {
        m.relb[k] = e[k] - 0.035 * y[k];
        m.remp[k] = e[k] + 0.035 * y[k];
        w[k] = e[k] + 0.26 * u[k];
        m.rwra[k] = w[k] - 0.025 * y[k];
        m.rwrb[k] = w[k] + 0.025 * y[k];
        m.rfin[k] = w[k] + 0.09 * u[k];
    }
    angles_of(&m, g, THROW_X, &a);
    const double gh[3] = {M_PI / 2, 0, -170 * DEG};
    expect_angles(&a, ZERO3, gh, M_PI / 2, ZERO3);
    assert_true(a.gh[2] < -2.9); /* external rotation is negative */
}

/* Anatomical arm, forearm swung forward by 0.55 rad about the epicondyle axis; then the hand
 * bent 0.3 rad further toward the palm (wrist flexion) and its styloids turned by a
 * pronation of 0.4 rad about the hand's axis. */
static void test_elbow_and_wrist(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    upright_trunk(&m);
    anatomical_arm(&m, g);
    const double f = 0.55, e[3] = {0.0, -0.18, 1.11};
    const double u[3] = {sin(f), 0.0, -cos(f)};
    double w[3];
    for (int k = 0; k < 3; k++)
        w[k] = e[k] + 0.26 * u[k];
    set3(m.rwra, w[0], w[1] - 0.025, w[2]);
    set3(m.rwrb, w[0], w[1] + 0.025, w[2]);
    for (int k = 0; k < 3; k++)
        m.rfin[k] = w[k] + 0.09 * u[k];
    angles_of(&m, g, THROW_X, &a);
    expect_angles(&a, ZERO3, ZERO3, f, ZERO3);

    /* Hand direction (wrist to finger) at f + 0.3 in the same sagittal plane (wrist flexion
     * toward the palm); the styloid axis, medial (+Y) before, turned about the hand's long
     * axis from medial toward the back of the hand by p (pronation). */
    const double wf = 0.3, p = 0.4;
    const double hd[3] = {sin(f + wf), 0.0, -cos(f + wf)};
    const double palm[3] = {cos(f + wf), 0.0, sin(f + wf)}; /* anterior of the hand */
    const double med[3] = {0.0, 1.0, 0.0};
    double sty[3];
    for (int k = 0; k < 3; k++)
        sty[k] = cos(p) * med[k] - sin(p) * palm[k];
    for (int k = 0; k < 3; k++) {
        m.rfin[k] = w[k] + 0.09 * hd[k];
        m.rwra[k] = w[k] - 0.025 * sty[k];
        m.rwrb[k] = w[k] + 0.025 * sty[k];
    }
    angles_of(&m, g, THROW_X, &a);
    const double wr[3] = {wf, 0.0, p};
    expect_angles(&a, ZERO3, ZERO3, f, wr);
}

/* The whole upright body (trunk and anatomical arm) turned 30 deg about the lab X axis
 * through the trunk, so that the head goes toward +Y (the glove side of a right-hander
 * throwing along +X): trunk lean +30 deg, the arm unchanged relative to the trunk. */
static void test_trunk_lean_30(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    upright_trunk(&m);
    anatomical_arm(&m, g);
    double *pts[] = {m.c7,   m.t10,  m.clav, m.strn, m.rsaa, m.rsac, m.rspc,
                     m.relb, m.remp, m.rwra, m.rwrb, m.rfin, g};
    const double c = cos(30 * DEG), s = sin(30 * DEG), zc = 1.2;
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        double y = pts[k][1], z = pts[k][2] - zc;
        /* A point above the pivot moves toward +Y. */
        pts[k][1] = c * y + s * z;
        pts[k][2] = zc - s * y + c * z;
    }
    angles_of(&m, g, THROW_X, &a);
    const double tr[3] = {0.0, 30 * DEG, 0.0};
    expect_angles(&a, tr, ZERO3, 0.0, ZERO3);
    /* The throwing-side shoulder is now above the glove-side one (the mirror image of the
     * GHJC, turned the same way). */
    double glove_z = zc - s * 0.18 + c * (1.40 - zc);
    assert_true(g[2] > glove_z + 0.1);
}

/* Set position of a right-hander: glove side toward the target (+X), chest facing -Y:
 * trunk rotation -90 deg; bent forward by 0.2 rad it also shows anterior tilt. */
static void test_set_position(void **state)
{
    (void)state;
    kin_frames_markers m;
    double g[3];
    struct angles a;
    set3(m.t10, 0.0, 0.10, 1.05);
    set3(m.c7, 0.0, 0.10, 1.45);
    set3(m.clav, 0.0, -0.08, 1.36);
    set3(m.strn, 0.0, -0.10, 1.15);
    /* Arm hanging at the right side, which now is toward -X. */
    set3(g, -0.18, 0.0, 1.40);
    set3(m.relb, -0.215, 0.0, 1.11);
    set3(m.remp, -0.145, 0.0, 1.11);
    set3(m.rwra, -0.205, 0.0, 0.85);
    set3(m.rwrb, -0.155, 0.0, 0.85);
    set3(m.rfin, -0.18, 0.0, 0.76);
    angles_of(&m, g, THROW_X, &a);
    const double tr[3] = {0.0, 0.0, -M_PI / 2};
    expect_angles(&a, tr, ZERO3, 0.0, ZERO3);

    /* Facing the target and bent forward (head toward +X) by 0.2 rad: anterior tilt. */
    kin_frames_markers f;
    double gf[3];
    upright_trunk(&f);
    anatomical_arm(&f, gf);
    double *pts[] = {f.c7,   f.t10,  f.clav, f.strn, f.rsaa, f.rsac, f.rspc,
                     f.relb, f.remp, f.rwra, f.rwrb, f.rfin, gf};
    const double c = cos(0.2), s = sin(0.2), zc = 1.0;
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        double x = pts[k][0], z = pts[k][2] - zc;
        pts[k][0] = c * x + s * z;
        pts[k][2] = zc - s * x + c * z;
    }
    angles_of(&f, gf, THROW_X, &a);
    const double tilt[3] = {0.2, 0.0, 0.0};
    expect_angles(&a, tilt, ZERO3, 0.0, ZERO3);
}

/* Dissertation worked example: shoulder, elbow and wrist markers (mm) that give an elbow
 * angle of 0.55 rad.  The angle between the upper-arm and forearm lines is computed here;
 * the module, given epicondyle markers on the normal of the arm's plane, must agree. */
static void test_worked_example(void **state)
{
    (void)state;
    const double S[3] = {0.7076, 0.0592, 1.4143}, E[3] = {0.6770, 0.0625, 1.1172},
                 W[3] = {0.7714, -0.0237, 0.8638};
    double ua[3], fa[3], n[3];
    for (int k = 0; k < 3; k++) {
        ua[k] = E[k] - S[k];
        fa[k] = W[k] - E[k];
    }
    double dot = ua[0] * fa[0] + ua[1] * fa[1] + ua[2] * fa[2];
    double lu = sqrt(ua[0] * ua[0] + ua[1] * ua[1] + ua[2] * ua[2]);
    double lf = sqrt(fa[0] * fa[0] + fa[1] * fa[1] + fa[2] * fa[2]);
    double angle = acos(dot / (lu * lf));
    assert_true(fabs(angle - 0.55) < 0.005);
    /* Normal of the plane, oriented so that the forearm swings toward x_h = y_h x z_h. */
    n[0] = ua[1] * fa[2] - ua[2] * fa[1];
    n[1] = ua[2] * fa[0] - ua[0] * fa[2];
    n[2] = ua[0] * fa[1] - ua[1] * fa[0];
    double ln = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++)
        n[k] /= ln;
    double zh[3] = {-ua[0] / lu, -ua[1] / lu, -ua[2] / lu}, xh[3];
    xh[0] = n[1] * zh[2] - n[2] * zh[1];
    xh[1] = n[2] * zh[0] - n[0] * zh[2];
    xh[2] = n[0] * zh[1] - n[1] * zh[0];
    if (xh[0] * fa[0] + xh[1] * fa[1] + xh[2] * fa[2] < 0)
        for (int k = 0; k < 3; k++)
            n[k] = -n[k];
    const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
    double relb[3], remp[3], ejc[3];
    for (int k = 0; k < 3; k++) {
        relb[k] = E[k] - 0.036 * n[k];
        remp[k] = E[k] + 0.036 * n[k];
        ejc[k] = 0.5 * (relb[k] + remp[k]);
    }
    kin_frames_frame h, f;
    assert_int_equal(kin_frames_humerus(S, ejc, relb, remp, &tol, &h), KIN_FRAMES_OK);
    assert_int_equal(kin_frames_forearm(ejc, W, &h, &tol, &f), KIN_FRAMES_OK);
    double flex, oop;
    assert_int_equal(kin_cardan_elbow(h.R, f.R, &flex, &oop), KIN_CARDAN_OK);
    assert_true(fabs(flex - angle) < 1e-9);
    assert_true(fabs(oop) < 1e-12);
}

/* ---- a synthesised pitch ----------------------------------------------------------- */

#define RATE 250.0
#define NFR 151

/* Smooth step centred at 0.35 s and its derivative. */
static double step(double t)
{
    return 0.5 * (1.0 + tanh((t - 0.35) / 0.06));
}
static double dstep(double t)
{
    double th = tanh((t - 0.35) / 0.06);
    return 0.5 * (1.0 - th * th) / 0.06;
}

/* The eleven clinical angles of the pitch at time t, and their rates. */
struct pitch_q {
    double trunk[3], gh[3], flex, wrist[3];
    double dtrunk[3], dgh[3], dflex, dwrist[3];
};

#define ER_AMP 3.1
#define ER_W 0.022

static void pitch_angles(double t, struct pitch_q *q)
{
    double s = step(t), ds = dstep(t);
    double x = (t - 0.40) / ER_W, gau = exp(-x * x);
    q->trunk[0] = 0.15 + 0.55 * s, q->dtrunk[0] = 0.55 * ds;
    q->trunk[1] = 0.05 + 0.45 * s, q->dtrunk[1] = 0.45 * ds;
    q->trunk[2] = -1.55 + 2.0 * s, q->dtrunk[2] = 2.0 * ds;
    q->gh[0] = 1.55 + 0.12 * sin(7 * t), q->dgh[0] = 0.84 * cos(7 * t);
    q->gh[1] = 0.35 - 0.7 * s, q->dgh[1] = -0.7 * ds;
    /* External rotation to -0.2 - 3.1 rad = -189 deg, then internal rotation. */
    q->gh[2] = -0.2 - ER_AMP * gau, q->dgh[2] = ER_AMP * gau * 2.0 * x / ER_W;
    q->flex = 1.7 - 1.2 * s, q->dflex = -1.2 * ds;
    q->wrist[0] = -0.6 + 0.9 * s, q->dwrist[0] = 0.9 * ds;
    q->wrist[1] = 0.15 * sin(5 * t), q->dwrist[1] = 0.75 * cos(5 * t);
    q->wrist[2] = 0.1 + 0.7 * s, q->dwrist[2] = 0.7 * ds;
}

/* Segment orientations built by intrinsic turns (written here) and the analytic lab-frame
 * angular velocity of each: the sum of each angle's rate times its rotation axis. */
struct pitch_frame {
    double R[4][9];   /* trunk, humerus, forearm, hand */
    double w[4][3];   /* lab angular velocity */
    kin_frames_markers m;
    double ghjc[3];
};

static void pitch_frame(double t, double heading, struct pitch_frame *p)
{
    struct pitch_q q;
    pitch_angles(t, &q);
    double E[9], a[3];
    axis_angle(EZ, heading, E);
    double w[3] = {0, 0, 0};
#define ADD(rate) for (int k = 0; k < 3; k++) w[k] += (rate) * a[k]
    turn(E, 1, q.trunk[0], a);
    ADD(q.dtrunk[0]);
    turn(E, 0, -q.trunk[1], a);
    ADD(-q.dtrunk[1]);
    turn(E, 2, q.trunk[2], a);
    ADD(q.dtrunk[2]);
    memcpy(p->R[0], E, sizeof E);
    memcpy(p->w[0], w, sizeof w);
    turn(E, 0, -q.gh[0], a);
    ADD(-q.dgh[0]);
    turn(E, 1, q.gh[1], a);
    ADD(q.dgh[1]);
    turn(E, 2, q.gh[2], a);
    ADD(q.dgh[2]);
    memcpy(p->R[1], E, sizeof E);
    memcpy(p->w[1], w, sizeof w);
    turn(E, 1, -q.flex, a);
    ADD(-q.dflex);
    memcpy(p->R[2], E, sizeof E);
    memcpy(p->w[2], w, sizeof w);
    turn(E, 1, -q.wrist[0], a);
    ADD(-q.dwrist[0]);
    turn(E, 0, q.wrist[1], a);
    ADD(q.dwrist[1]);
    turn(E, 2, q.wrist[2], a);
    ADD(q.dwrist[2]);
    memcpy(p->R[3], E, sizeof E);
    memcpy(p->w[3], w, sizeof w);
#undef ADD
    /* Markers at fixed local offsets; T10-CLAV and C7-STRN cross at the trunk origin. */
    const double ot[3] = {0.1 + 0.8 * t, 0.05 * t, 1.05 + 0.05 * sin(3 * t)};
    const double t10[3] = {-0.105, 0, -0.162}, clav[3] = {0.0945, 0, 0.1458},
                 c7[3] = {-0.105, 0, 0.254}, strn[3] = {0.0672, 0, -0.16256},
                 gl[3] = {-0.01, -0.182, 0.214}, sa[3] = {0.03, -0.19, 0.26},
                 sc[3] = {-0.005, -0.2, 0.265}, sp[3] = {-0.06, -0.17, 0.255};
    put(ot, p->R[0], t10, p->m.t10);
    put(ot, p->R[0], clav, p->m.clav);
    put(ot, p->R[0], c7, p->m.c7);
    put(ot, p->R[0], strn, p->m.strn);
    put(ot, p->R[0], sa, p->m.rsaa);
    put(ot, p->R[0], sc, p->m.rsac);
    put(ot, p->R[0], sp, p->m.rspc);
    put(ot, p->R[0], gl, p->ghjc);
    const double hum[3] = {0, 0, -0.2917}, el[3] = {0, -0.0365, 0.0071},
                 em[3] = {0, 0.0365, -0.0071}, fore[3] = {0, 0, -0.2633},
                 wa[3] = {0, -0.0281, -0.0044}, wb[3] = {0, 0.0281, 0.0044},
                 fin[3] = {0, 0, -0.0957};
    double ejc[3], wjc[3];
    put(p->ghjc, p->R[1], hum, ejc);
    put(ejc, p->R[1], el, p->m.relb);
    put(ejc, p->R[1], em, p->m.remp);
    put(ejc, p->R[2], fore, wjc);
    put(wjc, p->R[3], wa, p->m.rwra);
    put(wjc, p->R[3], wb, p->m.rwrb);
    put(wjc, p->R[3], fin, p->m.rfin);
}

/* max over [t0, t1] of the Frobenius norm of the third derivative of segment k's rotation,
 * by five-point differences of the analytic orientation (step 2e-4 s), sampled at 9 points. */
static double max_third(double t0, double t1, double heading, int seg)
{
    const double d = 2e-4;
    double best = 0.0;
    for (int j = 0; j <= 8; j++) {
        double t = t0 + (t1 - t0) * j / 8.0;
        struct pitch_frame f[4];
        pitch_frame(t - 2 * d, heading, &f[0]);
        pitch_frame(t - d, heading, &f[1]);
        pitch_frame(t + d, heading, &f[2]);
        pitch_frame(t + 2 * d, heading, &f[3]);
        double s = 0.0;
        for (int k = 0; k < 9; k++) {
            double v = (f[3].R[seg][k] - 2 * f[2].R[seg][k] + 2 * f[1].R[seg][k] -
                        f[0].R[seg][k]) /
                       (2 * d * d * d);
            s += v * v;
        }
        if (sqrt(s) > best)
            best = sqrt(s);
    }
    return best;
}

/* Runs the module chain over the pitch's markers: angles (unwrapped) and segment rotations. */
struct chain {
    double q[10][NFR];
    double R[4][NFR * 9];
};

static void run_chain(const kin_frames_markers *m, const double *ghjc, const double throw_dir[3],
                      struct chain *c, int *wraps)
{
    *wraps = 0;
    for (int i = 0; i < NFR; i++) {
        kin_frames_segments s;
        double tr[3], gh[3], wr[3], flex;
        assert_int_equal(kin_frames_build(m + i, ghjc + 3 * i, NULL, &s), KIN_FRAMES_OK);
        assert_int_equal(kin_cardan_trunk(s.trunk.R, throw_dir, LOCK, tr), KIN_CARDAN_OK);
        assert_int_equal(kin_cardan_gh(s.trunk.R, s.humerus.R, LOCK, gh), KIN_CARDAN_OK);
        assert_int_equal(kin_cardan_elbow(s.humerus.R, s.forearm.R, &flex, NULL),
                         KIN_CARDAN_OK);
        assert_int_equal(kin_cardan_wrist(s.forearm.R, s.hand.R, LOCK, wr), KIN_CARDAN_OK);
        const double v[10] = {tr[0], tr[1], tr[2], gh[0], gh[1], gh[2],
                              flex,  wr[0], wr[1], wr[2]};
        for (int k = 0; k < 10; k++)
            c->q[k][i] = v[k];
        memcpy(c->R[0] + 9 * i, s.trunk.R, sizeof s.trunk.R);
        memcpy(c->R[1] + 9 * i, s.humerus.R, sizeof s.humerus.R);
        memcpy(c->R[2] + 9 * i, s.forearm.R, sizeof s.forearm.R);
        memcpy(c->R[3] + 9 * i, s.hand.R, sizeof s.hand.R);
    }
    for (int k = 0; k < 10; k++) {
        for (int i = 1; i < NFR; i++)
            if (fabs(c->q[k][i] - c->q[k][i - 1]) > M_PI)
                (*wraps)++;
        assert_int_equal(kin_cardan_unwrap(c->q[k], NFR), KIN_CARDAN_OK);
    }
}

static void test_pitch(void **state)
{
    (void)state;
    static kin_frames_markers m[NFR];
    static double g[NFR * 3];
    static struct chain c;
    static struct pitch_frame pf[NFR];
    const double heading = 17.0 * DEG, h = 1.0 / RATE;
    const double dir[3] = {cos(heading), sin(heading), 0.0};
    for (int i = 0; i < NFR; i++) {
        pitch_frame(i * h, heading, &pf[i]);
        m[i] = pf[i].m;
        memcpy(g + 3 * i, pf[i].ghjc, sizeof pf[i].ghjc);
    }
    int wraps;
    run_chain(m, g, dir, &c, &wraps);
    assert_true(wraps >= 1); /* the raw GH rotation crossed -180 deg */

    double min_ax = 0.0, max_ir = 0.0;
    for (int i = 0; i < NFR; i++) {
        struct pitch_q q;
        pitch_angles(i * h, &q);
        const double want[10] = {q.trunk[0], q.trunk[1], q.trunk[2], q.gh[0],    q.gh[1],
                                 q.gh[2],    q.flex,     q.wrist[0], q.wrist[1], q.wrist[2]};
        for (int k = 0; k < 10; k++)
            assert_true(fabs(c.q[k][i] - want[k]) < 1e-6);
        if (q.gh[2] < min_ax)
            min_ax = q.gh[2];
        if (q.dgh[2] > max_ir)
            max_ir = q.dgh[2];
    }
    assert_true(min_ax < -170 * DEG);
    assert_true(max_ir > 6000 * DEG);
    /* The recovered series shows the same internal-rotation speed. */
    double max_cd = 0.0;
    for (int i = 1; i < NFR - 1; i++) {
        double v = (c.q[5][i + 1] - c.q[5][i - 1]) / (2 * h);
        if (v > max_cd)
            max_cd = v;
    }
    assert_true(max_cd > 6000 * DEG);

    /* Angular velocity vectors: within (h^2 / 6) max |R'''| of the analytic ones at central
     * frames and h^2 max |R'''| at the two one-sided ends, in the lab and in the segment. */
    static double wb[NFR * 3], wl[NFR * 3];
    for (int seg = 0; seg < 4; seg++) {
        size_t nn;
        assert_int_equal(kin_cardan_omega(c.R[seg], NFR, h, wb, wl, &nn), KIN_CARDAN_OK);
        assert_int_equal(nn, 0);
        double worst_ratio = 0.0;
        for (int i = 0; i < NFR; i++) {
            double t = i * h, bound;
            if (i == 0)
                bound = h * h * max_third(t, t + 2 * h, heading, seg);
            else if (i == NFR - 1)
                bound = h * h * max_third(t - 2 * h, t, heading, seg);
            else
                bound = h * h / 6.0 * max_third(t - h, t + h, heading, seg);
            bound = 1.1 * bound + 1e-9;
            const double *Ri = c.R[seg] + 9 * i, *w = pf[i].w[seg];
            for (int k = 0; k < 3; k++) {
                double body = Ri[k] * w[0] + Ri[3 + k] * w[1] + Ri[6 + k] * w[2];
                assert_true(fabs(wl[3 * i + k] - w[k]) <= bound);
                assert_true(fabs(wb[3 * i + k] - body) <= bound);
                double r = fabs(wl[3 * i + k] - w[k]) / bound;
                if (r > worst_ratio)
                    worst_ratio = r;
            }
        }
        /* The bound is not vacuous: the largest error uses a good part of it. */
        assert_true(worst_ratio > 0.2);
    }
}

/* A left-hander doing the same pitch is the right-hander reflected in the vertical plane that
 * holds the throw direction (through the lab origin).  Mirrored (lab Y -> -Y, and the throw
 * direction with it) he must give the right-hander's angles. */
static void test_left_handed_mirror(void **state)
{
    (void)state;
    static kin_frames_markers mr[NFR], ml[NFR];
    static double gr[NFR * 3], gl[NFR * 3];
    static struct chain cr, cl;
    const double heading = 23.0 * DEG, h = 1.0 / RATE;
    const double dir[3] = {cos(heading), sin(heading), 0.0};
    const double nrm[3] = {-sin(heading), cos(heading), 0.0}; /* normal of the plane */
    for (int i = 0; i < NFR; i++) {
        struct pitch_frame pf;
        pitch_frame(i * h, heading, &pf);
        mr[i] = pf.m;
        memcpy(gr + 3 * i, pf.ghjc, sizeof pf.ghjc);
        ml[i] = pf.m;
        memcpy(gl + 3 * i, pf.ghjc, sizeof pf.ghjc);
        double *pts[] = {ml[i].c7,   ml[i].t10,  ml[i].clav, ml[i].strn, ml[i].rsaa,
                         ml[i].rsac, ml[i].rspc, ml[i].relb, ml[i].remp, ml[i].rwra,
                         ml[i].rwrb, ml[i].rfin, gl + 3 * i};
        for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
            double d = pts[k][0] * nrm[0] + pts[k][1] * nrm[1];
            for (int j = 0; j < 2; j++)
                pts[k][j] -= 2.0 * d * nrm[j];
        }
    }
    int wraps;
    double mdir[3] = {dir[0], dir[1], dir[2]};
    for (int i = 0; i < NFR; i++)
        kin_frames_mirror_markers(&ml[i]);
    kin_frames_mirror_points(gl, NFR);
    kin_frames_mirror_points(mdir, 1);
    run_chain(mr, gr, dir, &cr, &wraps);
    run_chain(ml, gl, mdir, &cl, &wraps);
    for (int k = 0; k < 10; k++)
        for (int i = 0; i < NFR; i++)
            assert_true(fabs(cl.q[k][i] - cr.q[k][i]) < 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_anatomical),
        cmocka_unit_test(test_abduction_90),
        cmocka_unit_test(test_external_rotation_90),
        cmocka_unit_test(test_external_rotation_170),
        cmocka_unit_test(test_elbow_and_wrist),
        cmocka_unit_test(test_trunk_lean_30),
        cmocka_unit_test(test_set_position),
        cmocka_unit_test(test_worked_example),
        cmocka_unit_test(test_pitch),
        cmocka_unit_test(test_left_handed_mirror),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
