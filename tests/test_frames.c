/* test_frames.c - joint centres, segment frames, mirror and segment lengths of
 * src/kin/frames.c (MODEL.md 1, 2, 4).  Markers are placed by geometry written here: each
 * segment's markers sit at fixed local offsets in a frame whose axes this file builds with
 * the axis-angle formula, so the expected origins and axes are known exactly. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "kin/frames.h"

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

/* out = o + R l */
static void place(const double o[3], const double R[9], const double l[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = o[r] + R[3 * r] * l[0] + R[3 * r + 1] * l[1] + R[3 * r + 2] * l[2];
}

static void expect_vec(const double *a, const double *b, size_t n, double tol)
{
    for (size_t k = 0; k < n; k++)
        assert_true(fabs(a[k] - b[k]) <= tol);
}

static uint64_t rng = 88172645463325252ULL;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Local marker offsets (m).  Trunk: T10-CLAV and C7-STRN both pass through the local origin
 * and C7 - T10 is along local z, so the built trunk frame must equal the placing frame. */
static const double T10_L[3] = {-0.105, 0.0, -0.162}, CLAV_L[3] = {0.0945, 0.0, 0.1458};
static const double C7_L[3] = {-0.105, 0.0, 0.254}, STRN_L[3] = {0.0672, 0.0, -0.16256};
/* Epicondyles and styloids: offsets in the local y-z plane, symmetric about the centre, so
 * the built y axis needs the orthogonalisation against z to come out right. */
static const double ELB_L[3] = {0.0, -0.0365, 0.0071}, WR_L[3] = {0.0, -0.0281, -0.0044};

/* Builds a complete, random but anatomically shaped marker set and remembers the frames it
 * was built from. */
struct pose {
    kin_frames_markers m;
    double ghjc[3];
    double ot[3], Rt[9], Rh[9], Rf[9], Rw[9];
    double ejc[3], wjc[3];
};

static void make_pose(struct pose *p)
{
    double ax[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5};
    axis_angle(ax, 2.0 * urand(), p->Rt);
    const double ot[3] = {0.3 + urand(), -0.2 + urand(), 1.0 + 0.2 * urand()};
    memcpy(p->ot, ot, sizeof ot);
    place(ot, p->Rt, T10_L, p->m.t10);
    place(ot, p->Rt, CLAV_L, p->m.clav);
    place(ot, p->Rt, C7_L, p->m.c7);
    place(ot, p->Rt, STRN_L, p->m.strn);
    const double g_l[3] = {-0.01, -0.182, 0.214};
    place(ot, p->Rt, g_l, p->ghjc);
    const double sa[3] = {0.03, -0.19, 0.26}, sc[3] = {-0.005, -0.2, 0.265},
                 sp[3] = {-0.06, -0.17, 0.255};
    place(ot, p->Rt, sa, p->m.rsaa);
    place(ot, p->Rt, sc, p->m.rsac);
    place(ot, p->Rt, sp, p->m.rspc);
    double ah[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5};
    double A[9];
    axis_angle(ah, 2.5 * urand(), A);
    /* Rh = A Rt: any humerus orientation. */
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            p->Rh[3 * r + c] = A[3 * r] * p->Rt[c] + A[3 * r + 1] * p->Rt[3 + c] +
                               A[3 * r + 2] * p->Rt[6 + c];
    const double down_h[3] = {0, 0, -0.2917};
    place(p->ghjc, p->Rh, down_h, p->ejc);
    double mel[3] = {-ELB_L[0], -ELB_L[1], -ELB_L[2]};
    place(p->ejc, p->Rh, ELB_L, p->m.relb);
    place(p->ejc, p->Rh, mel, p->m.remp);
    /* Forearm: a pure hinge about y_h by flexion f. */
    double f = 2.2 * urand(), yh[3] = {p->Rh[1], p->Rh[4], p->Rh[7]}, Y[9];
    axis_angle(yh, -f, Y);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            p->Rf[3 * r + c] = Y[3 * r] * p->Rh[c] + Y[3 * r + 1] * p->Rh[3 + c] +
                               Y[3 * r + 2] * p->Rh[6 + c];
    const double down_f[3] = {0, 0, -0.2633};
    place(p->ejc, p->Rf, down_f, p->wjc);
    double aw[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5}, W[9];
    axis_angle(aw, 1.2 * urand(), W);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            p->Rw[3 * r + c] = W[3 * r] * p->Rf[c] + W[3 * r + 1] * p->Rf[3 + c] +
                               W[3 * r + 2] * p->Rf[6 + c];
    double mwr[3] = {-WR_L[0], -WR_L[1], -WR_L[2]};
    place(p->wjc, p->Rw, WR_L, p->m.rwra);
    place(p->wjc, p->Rw, mwr, p->m.rwrb);
    const double fin[3] = {0, 0, -0.0957};
    place(p->wjc, p->Rw, fin, p->m.rfin);
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < KIN_FRAMES_NSTATUS; s++) {
        const char *msg = kin_frames_strerror(s);
        assert_non_null(msg);
        assert_true(strlen(msg) > 5);
        assert_null(strstr(msg, "unknown"));
    }
    assert_non_null(strstr(kin_frames_strerror(-3), "unknown"));
    assert_non_null(strstr(kin_frames_strerror(KIN_FRAMES_NSTATUS), "unknown"));
}

/* Two skew lines with known closest points (0.3, 0, 0) and (0.3, 0, 0.5), then rotated and
 * shifted. */
static void test_line_midpoint(void **state)
{
    (void)state;
    const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
    double R[9], o[3] = {0.41, -1.3, 0.87}, ax[3] = {0.2, 0.9, -0.4};
    axis_angle(ax, 1.13, R);
    const double la0[3] = {-0.4, 0, 0}, la1[3] = {1.1, 0, 0};
    const double lb0[3] = {0.3, -0.7, 0.5}, lb1[3] = {0.3, 0.25, 0.5};
    const double lmid[3] = {0.3, 0, 0.25};
    double a0[3], a1[3], b0[3], b1[3], mid[3], want[3];
    place(o, R, la0, a0);
    place(o, R, la1, a1);
    place(o, R, lb0, b0);
    place(o, R, lb1, b1);
    place(o, R, lmid, want);
    assert_int_equal(kin_frames_line_midpoint(a0, a1, b0, b1, &tol, mid), KIN_FRAMES_OK);
    expect_vec(mid, want, 3, 1e-14);
    /* Parallel: the second line along the first's direction. */
    const double lc0[3] = {0.0, 0.2, 0.1}, lc1[3] = {0.9, 0.2, 0.1 + 0.9 * 1e-3};
    double c0[3], c1[3];
    place(o, R, lc0, c0);
    place(o, R, lc1, c1);
    assert_int_equal(kin_frames_line_midpoint(a0, a1, c0, c1, &tol, mid), KIN_FRAMES_EPARALLEL);
    assert_int_equal(kin_frames_line_midpoint(a0, a0, b0, b1, &tol, mid),
                     KIN_FRAMES_ECOINCIDENT);
    assert_int_equal(kin_frames_line_midpoint(a0, a1, b1, b1, &tol, mid),
                     KIN_FRAMES_ECOINCIDENT);
    double bad[3] = {0, NAN, 0};
    assert_int_equal(kin_frames_line_midpoint(a0, a1, bad, b1, &tol, mid), KIN_FRAMES_ENAN);
    assert_int_equal(kin_frames_line_midpoint(a0, a1, b0, b1, NULL, mid), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_line_midpoint(a0, a1, b0, NULL, &tol, mid), KIN_FRAMES_EARG);
    const kin_frames_tol bad_tol[3] = {{0.0, 0.01}, {1e-4, 0.0}, {1e-4, 1.0}};
    for (int k = 0; k < 3; k++)
        assert_int_equal(kin_frames_line_midpoint(a0, a1, b0, b1, &bad_tol[k], mid),
                         KIN_FRAMES_EARG);
}

/* Random poses: every built frame equals the frame the markers were placed from. */
static void test_build_random(void **state)
{
    (void)state;
    for (int t = 0; t < 300; t++) {
        struct pose p;
        kin_frames_segments s;
        make_pose(&p);
        assert_int_equal(kin_frames_build(&p.m, p.ghjc, NULL, &s), KIN_FRAMES_OK);
        expect_vec(s.trunk.o, p.ot, 3, 1e-12);
        expect_vec(s.trunk.R, p.Rt, 9, 1e-12);
        expect_vec(s.ejc, p.ejc, 3, 1e-12);
        expect_vec(s.wjc, p.wjc, 3, 1e-12);
        expect_vec(s.humerus.o, p.ghjc, 3, 1e-15);
        expect_vec(s.humerus.R, p.Rh, 9, 1e-12);
        expect_vec(s.forearm.o, p.ejc, 3, 1e-12);
        expect_vec(s.forearm.R, p.Rf, 9, 1e-12);
        expect_vec(s.hand.o, p.wjc, 3, 1e-12);
        expect_vec(s.hand.R, p.Rw, 9, 1e-12);
    }
}

/* kin_frames_build is its steps in order: the trunk, the joint centres, the humerus, forearm
 * and hand frames, each from the markers and the frames before it.  The kinematics of a
 * trial (src/kin/trial.c) finds the trunk and the joint centres first and builds only the
 * arm's frames from them; that must give the same bits and the same status as
 * kin_frames_build, also when a step fails. */
static void test_build_parts_bit_for_bit(void **state)
{
    (void)state;
    const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
    int failed = 0;
    for (int t = 0; t < 400; t++) {
        struct pose p;
        make_pose(&p);
        /* Every fourth pose with a degenerate arm: the elbow, wrist or finger markers made
         * to coincide, or the GHJC on the elbow. */
        switch (t % 16) {
        case 3: memcpy(p.m.rwra, p.m.rwrb, sizeof p.m.rwra); break;
        case 7: memcpy(p.m.rfin, p.wjc, sizeof p.m.rfin); break;
        case 11: memcpy(p.ghjc, p.ejc, sizeof p.ghjc); break;
        case 15: memcpy(p.m.relb, p.m.remp, sizeof p.m.relb); break;
        default: break;
        }
        kin_frames_segments whole, parts;
        memset(&whole, 0, sizeof whole);
        memset(&parts, 0, sizeof parts);
        int st_whole = kin_frames_build(&p.m, p.ghjc, &tol, &whole);
        kin_frames_frame trunk;
        double ejc[3], wjc[3];
        int st = kin_frames_joint_centres(&p.m, &tol, ejc, wjc);
        if (!st)
            st = kin_frames_trunk(&p.m, &tol, &trunk);
        if (!st) {
            parts.trunk = trunk;
            memcpy(parts.ejc, ejc, sizeof ejc);
            memcpy(parts.wjc, wjc, sizeof wjc);
            st = kin_frames_humerus(p.ghjc, parts.ejc, p.m.relb, p.m.remp, &tol, &parts.humerus);
            if (!st)
                st = kin_frames_forearm(parts.ejc, parts.wjc, &parts.humerus, &tol, &parts.forearm);
            if (!st)
                st = kin_frames_hand(parts.wjc, p.m.rfin, p.m.rwra, p.m.rwrb, &tol, &parts.hand);
            assert_int_equal(st, st_whole);
            assert_memory_equal(&parts, &whole, sizeof whole);
        } else {
            assert_int_equal(st, st_whole);
        }
        failed += st != 0;
    }
    assert_true(failed >= 50 && failed <= 150); /* the degenerate poses fail, the others do not */
}

/* A straight elbow leaves the forearm frame defined (its hinge comes from the humerus). */
static void test_straight_elbow(void **state)
{
    (void)state;
    const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
    kin_frames_frame h, f;
    const double g[3] = {0.1, -0.2, 1.4}, e[3] = {0.1, -0.2, 1.1}, w[3] = {0.1, -0.2, 0.83};
    const double relb[3] = {0.1, -0.235, 1.1}, remp[3] = {0.1, -0.165, 1.1};
    assert_int_equal(kin_frames_humerus(g, e, relb, remp, &tol, &h), KIN_FRAMES_OK);
    assert_int_equal(kin_frames_forearm(e, w, &h, &tol, &f), KIN_FRAMES_OK);
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    expect_vec(h.R, I, 9, 1e-15);
    expect_vec(f.R, I, 9, 1e-15);
}

/* Every degenerate configuration returns its status through kin_frames_build. */
static void test_degenerate(void **state)
{
    (void)state;
    struct pose p0;
    make_pose(&p0);
    kin_frames_segments s;
    struct pose p;
    const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;

    p = p0; /* C7 on T10: no trunk Z (the C7-STRN line still exists) */
    memcpy(p.m.c7, p.m.t10, sizeof p.m.c7);
    memcpy(p.m.strn, p.m.clav, sizeof p.m.strn);
    p.m.strn[0] += 0.01;
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOINCIDENT);

    p = p0; /* CLAV on C7 */
    for (int k = 0; k < 3; k++)
        p.m.clav[k] = p.m.c7[k] + 1e-5;
    assert_int_equal(kin_frames_trunk(&p.m, &tol, &s.trunk), KIN_FRAMES_ECOINCIDENT);

    p = p0; /* CLAV straight above C7: Y undefined; lines kept crossing */
    for (int k = 0; k < 3; k++) {
        double z = p.Rt[3 * k + 2];
        p.m.clav[k] = p.m.c7[k] + 0.08 * z;
    }
    assert_int_equal(kin_frames_trunk(&p.m, &tol, &s.trunk), KIN_FRAMES_ECOLLINEAR);

    p = p0; /* STRN moved so that C7-STRN is parallel to T10-CLAV */
    for (int k = 0; k < 3; k++)
        p.m.strn[k] = p.m.c7[k] + (p.m.clav[k] - p.m.t10[k]);
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_EPARALLEL);

    p = p0; /* epicondyle markers swapped into one place */
    memcpy(p.m.remp, p.m.relb, sizeof p.m.remp);
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOINCIDENT);

    p = p0; /* styloids coincident */
    memcpy(p.m.rwrb, p.m.rwra, sizeof p.m.rwrb);
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOINCIDENT);

    p = p0; /* GHJC on the EJC */
    assert_int_equal(kin_frames_build(&p.m, p.ejc, &tol, &s), KIN_FRAMES_ECOINCIDENT);

    p = p0; /* epicondyle axis along the humerus */
    for (int k = 0; k < 3; k++) {
        double z = p.Rh[3 * k + 2];
        p.m.relb[k] = p.ejc[k] - 0.035 * z;
        p.m.remp[k] = p.ejc[k] + 0.035 * z;
    }
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOLLINEAR);

    p = p0; /* forearm along the hinge axis: no forearm x */
    for (int k = 0; k < 3; k++) {
        double y = p.Rh[3 * k + 1];
        double d = p.m.rwrb[k] - p.m.rwra[k];
        p.wjc[k] = p.ejc[k] + 0.26 * y;
        p.m.rwra[k] = p.wjc[k] - 0.5 * d;
        p.m.rwrb[k] = p.wjc[k] + 0.5 * d;
        p.m.rfin[k] = p.wjc[k] + 0.09 * y + 0.01 * p.Rh[3 * k];
    }
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOLLINEAR);

    p = p0; /* finger marker on the wrist centre */
    memcpy(p.m.rfin, p.wjc, sizeof p.m.rfin);
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOINCIDENT);

    p = p0; /* styloid axis along the hand's long axis */
    for (int k = 0; k < 3; k++) {
        double z = p.Rw[3 * k + 2];
        p.m.rwra[k] = p.wjc[k] - 0.03 * z;
        p.m.rwrb[k] = p.wjc[k] + 0.03 * z;
    }
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ECOLLINEAR);

    /* Non-finite markers, and the NULL / tolerance checks of every entry point. */
    double *fields[] = {p0.m.c7, p0.m.relb, p0.m.rwrb, p0.m.rfin};
    for (size_t k = 0; k < 4; k++) {
        p = p0;
        double *f = (double *)((char *)&p + ((char *)fields[k] - (char *)&p0));
        f[1] = NAN;
        assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, &s), KIN_FRAMES_ENAN);
    }
    p = p0;
    double gn[3] = {NAN, 0, 0};
    assert_int_equal(kin_frames_build(&p.m, gn, &tol, &s), KIN_FRAMES_ENAN);
    assert_int_equal(kin_frames_build(NULL, p.ghjc, &tol, &s), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_build(&p.m, NULL, &tol, &s), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &tol, NULL), KIN_FRAMES_EARG);
    const kin_frames_tol bad = {-1.0, 0.01};
    assert_int_equal(kin_frames_build(&p.m, p.ghjc, &bad, &s), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_trunk(&p.m, NULL, &s.trunk), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_joint_centres(&p.m, &tol, NULL, s.wjc), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_humerus(p.ghjc, p.ejc, p.m.relb, NULL, &tol, &s.humerus),
                     KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_forearm(p.ejc, p.wjc, NULL, &tol, &s.forearm), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_hand(p.wjc, p.m.rfin, p.m.rwra, p.m.rwrb, &bad, &s.hand),
                     KIN_FRAMES_EARG);
    kin_frames_frame hn;
    assert_int_equal(kin_frames_humerus(p.ghjc, p.ejc, p.m.relb, p.m.remp, &tol, &hn),
                     KIN_FRAMES_OK);
    hn.R[4] = NAN;
    assert_int_equal(kin_frames_forearm(p.ejc, p.wjc, &hn, &tol, &s.forearm), KIN_FRAMES_ENAN);
    double wn[3] = {0, 0, INFINITY};
    assert_int_equal(kin_frames_forearm(p.ejc, wn, &hn, &tol, &s.forearm), KIN_FRAMES_ENAN);
}

static void test_mirror(void **state)
{
    (void)state;
    double pts[9] = {0.1, 0.2, 0.3, -0.4, -0.5, 0.6, NAN, NAN, 1.0};
    kin_frames_mirror_points(pts, 3);
    const double want[6] = {0.1, -0.2, 0.3, -0.4, 0.5, 0.6};
    expect_vec(pts, want, 6, 0.0);
    assert_true(isnan(pts[6]) && isnan(pts[7]) && pts[8] == 1.0);
    kin_frames_mirror_points(NULL, 4);
    kin_frames_mirror_markers(NULL);
    struct pose p;
    make_pose(&p);
    kin_frames_markers m = p.m;
    kin_frames_mirror_markers(&m);
    const double *a = (const double *)&p.m, *b = (const double *)&m;
    size_t n = sizeof m / sizeof(double);
    assert_int_equal(n, 36);
    for (size_t k = 0; k < n; k++)
        assert_true(b[k] == (k % 3 == 1 ? -a[k] : a[k]));
}

/* Lengths over random poses have the values the construction fixes: the GHJC sits at
 * (g . z) = 0.214 on Z_T of the trunk origin, |CLAV - C7| is the local distance, and so on. */
static void test_lengths(void **state)
{
    (void)state;
    enum { N = 60 };
    kin_frames_markers m[N];
    kin_frames_segments s[N];
    double g[N * 3];
    unsigned char valid[N];
    for (int i = 0; i < N; i++) {
        struct pose p;
        make_pose(&p);
        m[i] = p.m;
        memcpy(g + 3 * i, p.ghjc, sizeof p.ghjc);
        assert_int_equal(kin_frames_build(&p.m, p.ghjc, NULL, s + i), KIN_FRAMES_OK);
        valid[i] = (unsigned char)(i % 7 != 3);
    }
    double cc[3] = {CLAV_L[0] - C7_L[0], CLAV_L[1] - C7_L[1], CLAV_L[2] - C7_L[2]};
    double want[8] = {0.214,
                      0.5 * sqrt(cc[0] * cc[0] + cc[1] * cc[1] + cc[2] * cc[2]),
                      sqrt(ELB_L[1] * ELB_L[1] + ELB_L[2] * ELB_L[2]),
                      0.2917,
                      0.2633,
                      sqrt(WR_L[1] * WR_L[1] + WR_L[2] * WR_L[2]),
                      2.0 * 0.0957,
                      sqrt(WR_L[1] * WR_L[1] + WR_L[2] * WR_L[2])};
    double L[8];
    size_t used = 0;
    assert_int_equal(kin_frames_lengths(m, s, g, NULL, N, L, &used), KIN_FRAMES_OK);
    assert_int_equal(used, N);
    expect_vec(L, want, 8, 1e-12);
    /* A frame with a NaN marker and the masked frames are left out; the rest keep the mean. */
    m[5].rfin[2] = NAN;
    g[3 * 9 + 1] = NAN;
    m[11].clav[0] = 100.0; /* masked below: would spoil L2 if used */
    valid[11] = 0;
    assert_int_equal(kin_frames_lengths(m, s, g, valid, N, L, &used), KIN_FRAMES_OK);
    assert_int_equal(used, N - 9 - 2 - 1); /* 9 masked by i % 7 == 3, frames 5 and 9, frame 11 */
    expect_vec(L, want, 8, 1e-12);
    memset(valid, 0, sizeof valid);
    assert_int_equal(kin_frames_lengths(m, s, g, valid, N, L, &used), KIN_FRAMES_EEMPTY);
    assert_int_equal(used, 0);
    assert_int_equal(kin_frames_lengths(m, s, g, NULL, 0, L, NULL), KIN_FRAMES_EEMPTY);
    assert_int_equal(kin_frames_lengths(NULL, s, g, NULL, N, L, NULL), KIN_FRAMES_EARG);
    assert_int_equal(kin_frames_lengths(m, s, g, NULL, N, NULL, NULL), KIN_FRAMES_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),     cmocka_unit_test(test_line_midpoint),
        cmocka_unit_test(test_build_random), cmocka_unit_test(test_straight_elbow),
        cmocka_unit_test(test_degenerate),   cmocka_unit_test(test_mirror),
        cmocka_unit_test(test_lengths),      cmocka_unit_test(test_build_parts_bit_for_bit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
