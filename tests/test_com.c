/* test_com.c - src/kin/com.c against closed forms: Harrington's hip joint centres of a pelvis
 * placed by a known rotation (the regression evaluated by hand in the pelvis's own axes), the
 * chord knee centre of a leg built around a known knee centre, the knee flexion of a leg bent
 * by a known angle, the hip angles of a thigh turned by known angles in a turned pelvis, the
 * whole-body centre of mass by its linearity in each point (moving one
 * marker by d moves it by that point's share of de Leva's masses) and by symmetry, and a
 * whole trial whose knee and body move by known functions of time. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/com.h"
#include "kin_testutil.h"

#define PI 3.14159265358979323846

static void rotz(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    const double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}

static void rotx(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    const double M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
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

/* de Leva 1996 Table 4 (male) and Harrington 2007, as 017_body_com.sql stores them. */
static kin_com_params published(void)
{
    kin_com_params p = {.hjc_ap_pd = -0.24, .hjc_ap_0 = -0.0099, .hjc_sup_pw = -0.30, .hjc_sup_0 = -0.0109,
                        .hjc_lat_pw = 0.33, .hjc_lat_0 = 0.0073, .knee_offset_m = 0.05, .ankle_offset_m = 0.035,
                        .glove_offset = 0.17,
                        .mass = {0.0694, 0.4346, 0.0271, 0.0162, 0.0061, 0.1416, 0.0433, 0.0137},
                        .com = {0.0, 0.4486, 0.5772, 0.4574, 0.7900, 0.4095, 0.4459, 0.4415}};
    return p;
}

static void test_strerror_params(void **state)
{
    (void)state;
    for (int s = 0; s < KIN_COM_NSTATUS; s++)
        assert_null(strstr(kin_com_strerror(s), "unknown"));
    assert_non_null(strstr(kin_com_strerror(KIN_COM_NSTATUS), "unknown"));
    assert_non_null(strstr(kin_com_strerror(-1), "unknown"));
    /* every slot is a distinct field of the struct, every name distinct */
    kin_com_params p;
    memset(&p, 0, sizeof p);
    size_t n = kin_com_param_count();
    assert_true(n > 20);
    for (size_t i = 0; i < n; i++) {
        double *s = kin_com_param_slot(&p, i);
        assert_non_null(s);
        assert_true((char *)s >= (char *)&p && (char *)(s + 1) <= (char *)(&p + 1));
        *s += 1.0;
        for (size_t k = 0; k < i; k++)
            assert_string_not_equal(kin_com_param_name(i), kin_com_param_name(k));
    }
    for (size_t i = 0; i < n; i++)
        assert_true(*kin_com_param_slot(&p, i) == 1.0);
    assert_null(kin_com_param_slot(&p, n));
    assert_null(kin_com_param_name(n));
    /* de Leva's 14 segments make the whole body */
    kin_com_params q = published();
    double total = q.mass[KIN_COM_HEAD] + q.mass[KIN_COM_TRUNK];
    for (int s = KIN_COM_UPPER_ARM; s < KIN_COM_NSEG; s++)
        total += 2 * q.mass[s];
    KT_NEAR(total, 1.0, 1e-12);
}

/* ASIS 0.25 m apart, PSIS 0.09 m apart and 0.17 m behind: PW = 0.25, PD = 0.17.  In the
 * pelvis's axes the left hip is at (-0.24 PD - 0.0099, 0.33 PW + 0.0073, -0.30 PW - 0.0109). */
static void test_hjc(void **state)
{
    (void)state;
    kin_com_params p = published();
    const double loc[4][3] = {{0, 0.125, 0}, {0, -0.125, 0}, {-0.17, 0.045, 0}, {-0.17, -0.045, 0}};
    const double want_l[3] = {-0.24 * 0.17 - 0.0099, 0.33 * 0.25 + 0.0073, -0.30 * 0.25 - 0.0109};
    const double want_r[3] = {want_l[0], -want_l[1], want_l[2]};
    double A[9], B[9], Q[9], o[3] = {1.3, -0.4, 0.95};
    rotz(0.7, A);
    rotx(-0.3, B);
    mul(A, B, Q);
    double m[4][3], l[3], r[3], el[3], er[3];
    for (int i = 0; i < 4; i++)
        place(o, Q, loc[i], m[i]);
    assert_int_equal(kin_com_hjc(m[0], m[1], m[2], m[3], &p, l, r), KIN_COM_OK);
    place(o, Q, want_l, el);
    place(o, Q, want_r, er);
    for (int k = 0; k < 3; k++) {
        KT_NEAR(l[k], el[k], 1e-12);
        KT_NEAR(r[k], er[k], 1e-12);
    }
    m[0][1] = NAN;
    assert_int_equal(kin_com_hjc(m[0], m[1], m[2], m[3], &p, l, r), KIN_COM_ENAN);
    assert_int_equal(kin_com_hjc(m[1], m[1], m[2], m[3], &p, l, r), KIN_COM_EGEOM);
    assert_int_equal(kin_com_hjc(NULL, m[1], m[2], m[3], &p, l, r), KIN_COM_EARG);
}

/* A thigh from the hip (0,0,0.9) to the knee centre K, bent forward; the knee marker 0.05 m
 * lateral of K along the knee axis (normal to the thigh), the wand 0.07 m lateral of the
 * mid-thigh: the chord with offset 0.05 gives K back, in any placement. */
static void test_chord(void **state)
{
    (void)state;
    const double hip[3] = {0, 0, 0.9};
    const double dir[3] = {sin(0.6), 0, -cos(0.6)}; /* thigh down and forward, in the x-z plane */
    double K[3], M[3], W[3];
    for (int k = 0; k < 3; k++) {
        K[k] = hip[k] + 0.42 * dir[k];
        M[k] = K[k] + (k == 1 ? 0.05 : 0.0);
        W[k] = 0.5 * (hip[k] + K[k]) + (k == 1 ? 0.07 : 0.0);
    }
    double R[9], o[3] = {0.2, 0.3, 0.0};
    rotz(-1.1, R);
    double a[3], w[3], m[3], kk[3], j[3];
    place(o, R, hip, a);
    place(o, R, W, w);
    place(o, R, M, m);
    place(o, R, K, kk);
    assert_int_equal(kin_com_chord(a, w, m, 0.05, j), KIN_COM_OK);
    for (int k = 0; k < 3; k++)
        KT_NEAR(j[k], kk[k], 1e-12);
    /* a zero offset is the marker itself */
    assert_int_equal(kin_com_chord(a, w, m, 0.0, j), KIN_COM_OK);
    for (int k = 0; k < 3; k++)
        KT_NEAR(j[k], m[k], 1e-15);
    /* the wand on the line hip-marker, an offset as long as the thigh, bad offsets */
    double onl[3];
    for (int k = 0; k < 3; k++)
        onl[k] = 0.5 * (a[k] + m[k]);
    assert_int_equal(kin_com_chord(a, onl, m, 0.05, j), KIN_COM_EGEOM);
    assert_int_equal(kin_com_chord(a, w, m, 0.5, j), KIN_COM_EGEOM);
    assert_int_equal(kin_com_chord(a, w, m, -0.01, j), KIN_COM_EARG);
    assert_int_equal(kin_com_chord(a, w, m, NAN, j), KIN_COM_EARG);
    w[2] = INFINITY;
    assert_int_equal(kin_com_chord(a, w, m, 0.05, j), KIN_COM_ENAN);
}

/* Hip above the knee, the shank bent back by f about the knee's axis (y): flexion f for the
 * left knee (marker at +y) and for the right (marker at -y), -f for hyperextension, in any
 * placement. */
static void test_knee_flexion(void **state)
{
    (void)state;
    const double angles[] = {0.0, 0.3, 1.2, 2.0, -0.1};
    double R[9], o[3] = {1, 2, 0};
    rotz(2.5, R);
    for (size_t i = 0; i < sizeof angles / sizeof angles[0]; i++) {
        double f = angles[i];
        const double hip[3] = {0, 0, 1.0}, knee[3] = {0, 0, 0.55};
        const double ank[3] = {-0.45 * sin(f), 0, 0.55 - 0.45 * cos(f)};
        for (int left = 0; left <= 1; left++) {
            const double kne[3] = {0, left ? 0.05 : -0.05, 0.55};
            double h[3], k[3], a[3], m[3], got;
            place(o, R, hip, h);
            place(o, R, knee, k);
            place(o, R, ank, a);
            place(o, R, kne, m);
            assert_int_equal(kin_com_knee_flexion(h, k, a, m, left, &got), KIN_COM_OK);
            KT_NEAR(got, f, 1e-12);
        }
    }
    const double h[3] = {0, 0, 1}, k[3] = {0, 0, 0.5}, a[3] = {0, 0, 0};
    double got;
    assert_int_equal(kin_com_knee_flexion(h, k, a, k, 1, &got), KIN_COM_EGEOM);
    const double bad[3] = {0, NAN, 0};
    assert_int_equal(kin_com_knee_flexion(h, k, bad, k, 1, &got), KIN_COM_ENAN);
}

static void roty(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    const double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

/* The thigh of a turned pelvis Q, bent by known clinical angles: R_thigh = Q Ry(-flex)
 * Rx(s abd) Rz(-s ir) (s = +1 left, -1 right) built from elementary matrices here; the knee
 * centre 0.42 m down the thigh's -z, the knee marker 0.05 m lateral along its y.  The thigh
 * frame and the hip angles come back.  Then plain geometry: a knee moved forward by f is
 * flexion f, a knee moved away from the midline by a is abduction a, on either side. */
static void test_hip(void **state)
{
    (void)state;
    double A[9], B[9], Q[9];
    rotz(0.9, A);
    rotx(0.2, B);
    mul(A, B, Q);
    const double hjc[3] = {0.3, -0.2, 0.95};
    const double cases[][3] = {{0.4, 0.1, 0.2}, {-0.2, -0.15, -0.3}, {1.4, 0.3, 0.5}, {0, 0, 0}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++)
        for (int left = 0; left <= 1; left++) {
            double sgn = left ? 1 : -1, Ry_[9], Rx_[9], Rz_[9], T1[9], T2[9], Rt[9];
            roty(-cases[c][0], Ry_);
            rotx(sgn * cases[c][1], Rx_);
            rotz(-sgn * cases[c][2], Rz_);
            mul(Q, Ry_, T1);
            mul(T1, Rx_, T2);
            mul(T2, Rz_, Rt);
            double kjc[3], kne[3];
            for (int r = 0; r < 3; r++) {
                kjc[r] = hjc[r] - 0.42 * Rt[3 * r + 2];
                kne[r] = kjc[r] + sgn * 0.05 * Rt[3 * r + 1];
            }
            kin_frames_frame th;
            assert_int_equal(kin_com_thigh(hjc, kjc, kne, left, &th), KIN_COM_OK);
            for (int k = 0; k < 9; k++)
                KT_NEAR(th.R[k], Rt[k], 1e-12);
            double ang[3];
            assert_int_equal(kin_com_hip(Q, th.R, left, ang), KIN_COM_OK);
            for (int k = 0; k < 3; k++)
                KT_NEAR(ang[k], cases[c][k], 1e-12);
        }
    /* geometry in an upright pelvis (identity): flexion f, abduction a */
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, f = 0.7, a = 0.25;
    for (int left = 0; left <= 1; left++) {
        double sgn = left ? 1 : -1, ang[3];
        kin_frames_frame th;
        double kf[3] = {hjc[0] + 0.42 * sin(f), hjc[1], hjc[2] - 0.42 * cos(f)};
        double nf[3] = {kf[0], kf[1] + sgn * 0.05, kf[2]};
        assert_int_equal(kin_com_thigh(hjc, kf, nf, left, &th), KIN_COM_OK);
        assert_int_equal(kin_com_hip(I, th.R, left, ang), KIN_COM_OK);
        KT_NEAR(ang[0], f, 1e-12);
        KT_NEAR(ang[1], 0, 1e-12);
        KT_NEAR(ang[2], 0, 1e-12);
        double ka[3] = {hjc[0], hjc[1] + sgn * 0.42 * sin(a), hjc[2] - 0.42 * cos(a)};
        /* the knee marker on the knee's axis, normal to the abducted thigh: lateral and up */
        double na[3] = {ka[0], ka[1] + sgn * 0.05 * cos(a), ka[2] + 0.05 * sin(a)};
        assert_int_equal(kin_com_thigh(hjc, ka, na, left, &th), KIN_COM_OK);
        assert_int_equal(kin_com_hip(I, th.R, left, ang), KIN_COM_OK);
        KT_NEAR(ang[0], 0, 1e-12);
        KT_NEAR(ang[1], a, 1e-12);
        KT_NEAR(ang[2], 0, 1e-12);
    }
    double ang[3];
    kin_frames_frame th;
    assert_int_equal(kin_com_thigh(hjc, hjc, hjc, 1, &th), KIN_COM_EGEOM);
    const double bad[3] = {NAN, 0, 0};
    assert_int_equal(kin_com_thigh(hjc, bad, hjc, 1, &th), KIN_COM_ENAN);
    assert_int_equal(kin_com_hip(I, NULL, 1, ang), KIN_COM_EARG);
}

/* A pose of all 28 points, symmetric about the plane y = 0 except for what is named. */
typedef struct pose {
    double head[4][3], clav[3], c7[3], t10[3], hl[3], hr[3], kl[3], kr[3], al[3], ar[3], el[3], er[3], tl[3], tr[3];
    double ghjc[3], relb[3], remp[3], rwra[3], rwrb[3], rfin[3], lsho[3], lelb[3], lwra[3], lwrb[3], lfin[3];
} pose;

static void set(double p[3], double x, double y, double z)
{
    p[0] = x;
    p[1] = y;
    p[2] = z;
}

/* Mirror pairs share x and z; the throwing arm's shoulder centre is the glove side's (LSHO
 * moved 0.17 |LSHO - LELB| down the trunk axis, vertical here) mirrored; the elbow and wrist
 * centres of the throwing arm are its marker midpoints, equal to the glove side's mirrored. */
static void symmetric_pose(pose *s)
{
    set(s->head[0], 0.09, 0.065, 1.75);
    set(s->head[1], 0.09, -0.065, 1.75);
    set(s->head[2], -0.09, 0.065, 1.75);
    set(s->head[3], -0.09, -0.065, 1.75);
    set(s->clav, 0.05, 0, 1.45);
    set(s->c7, -0.08, 0, 1.5);
    set(s->t10, -0.1, 0, 1.2);
    set(s->hl, 0, 0.09, 0.95);
    set(s->hr, 0, -0.09, 0.95);
    set(s->kl, 0.02, 0.1, 0.5);
    set(s->kr, 0.02, -0.1, 0.5);
    set(s->al, -0.02, 0.12, 0.08);
    set(s->ar, -0.02, -0.12, 0.08);
    set(s->el, -0.06, 0.1, 0.02);
    set(s->er, -0.06, -0.1, 0.02);
    set(s->tl, 0.15, 0.11, 0.0);
    set(s->tr, 0.15, -0.11, 0.0);
    set(s->lsho, 0, 0.2, 1.45);
    set(s->lelb, 0.0, 0.25, 1.15);
    double drop = 0.17 * sqrt(0.05 * 0.05 + 0.3 * 0.3);
    set(s->ghjc, 0, -0.2, 1.45 - drop);
    set(s->relb, 0.02, -0.25, 1.15);
    set(s->remp, -0.02, -0.25, 1.15);
    set(s->lwra, 0.2, 0.27, 1.0);
    set(s->lwrb, 0.2, 0.23, 1.0);
    set(s->rwra, 0.2, -0.23, 1.0);
    set(s->rwrb, 0.2, -0.27, 1.0);
    set(s->lfin, 0.3, 0.25, 0.95);
    set(s->rfin, 0.3, -0.25, 0.95);
}

static void points_of(pose *s, kin_com_points *pt)
{
    *pt = (kin_com_points){.head = {s->head[0], s->head[1], s->head[2], s->head[3]}, .clav = s->clav, .c7 = s->c7,
                           .t10 = s->t10, .hjc_l = s->hl, .hjc_r = s->hr, .kjc_l = s->kl, .kjc_r = s->kr,
                           .ank_l = s->al, .ank_r = s->ar, .hee_l = s->el, .hee_r = s->er, .toe_l = s->tl,
                           .toe_r = s->tr, .ghjc = s->ghjc, .relb = s->relb, .remp = s->remp, .rwra = s->rwra,
                           .rwrb = s->rwrb, .rfin = s->rfin, .lsho = s->lsho, .lelb = s->lelb, .lwra = s->lwra,
                           .lwrb = s->lwrb, .lfin = s->lfin};
}

static void test_body(void **state)
{
    (void)state;
    kin_com_params p = published();
    pose s;
    symmetric_pose(&s);
    set(s.c7, -0.1, 0, 1.5); /* the trunk axis vertical: the glove shoulder drops straight down */
    kin_com_points pt;
    points_of(&s, &pt);
    double c0[3], c[3];
    assert_int_equal(kin_com_body(&pt, &p, c0), KIN_COM_OK);
    KT_NEAR(c0[1], 0.0, 1e-15); /* the symmetric pose's centre of mass is on its plane */
    assert_true(c0[2] > 0.8 && c0[2] < 1.2);
    /* linearity: one point moved by d moves the centre by its share of the body (total 1) */
    const double d[3] = {0.3, -0.2, 0.1};
    struct {
        double *pt;
        double share;
    } cases[] = {
        {s.tl, p.mass[KIN_COM_FOOT] * p.com[KIN_COM_FOOT]},
        {s.el, p.mass[KIN_COM_FOOT] * (1 - p.com[KIN_COM_FOOT])},
        {s.head[2], p.mass[KIN_COM_HEAD] / 4},
        {s.clav, p.mass[KIN_COM_TRUNK] * (1 - p.com[KIN_COM_TRUNK])},
        {s.hl, p.mass[KIN_COM_TRUNK] * p.com[KIN_COM_TRUNK] / 2 + p.mass[KIN_COM_THIGH] * (1 - p.com[KIN_COM_THIGH])},
        {s.kr, p.mass[KIN_COM_THIGH] * p.com[KIN_COM_THIGH] + p.mass[KIN_COM_SHANK] * (1 - p.com[KIN_COM_SHANK])},
        {s.ar, p.mass[KIN_COM_SHANK] * p.com[KIN_COM_SHANK]},
        {s.rfin, p.mass[KIN_COM_HAND] * p.com[KIN_COM_HAND]},
        {s.lfin, p.mass[KIN_COM_HAND] * p.com[KIN_COM_HAND]},
        {s.ghjc, p.mass[KIN_COM_UPPER_ARM] * (1 - p.com[KIN_COM_UPPER_ARM])},
        {s.relb, 0.5 * (p.mass[KIN_COM_UPPER_ARM] * p.com[KIN_COM_UPPER_ARM] +
                        p.mass[KIN_COM_FOREARM] * (1 - p.com[KIN_COM_FOREARM]))},
        {s.lwrb, 0.5 * (p.mass[KIN_COM_FOREARM] * p.com[KIN_COM_FOREARM] + p.mass[KIN_COM_HAND] * (1 - p.com[KIN_COM_HAND]))},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double keep[3];
        memcpy(keep, cases[i].pt, sizeof keep);
        for (int k = 0; k < 3; k++)
            cases[i].pt[k] += d[k];
        assert_int_equal(kin_com_body(&pt, &p, c), KIN_COM_OK);
        for (int k = 0; k < 3; k++)
            KT_NEAR(c[k] - c0[k], cases[i].share * d[k], 1e-14);
        memcpy(cases[i].pt, keep, sizeof keep);
    }
    /* the glove shoulder: LSHO moved along the (vertical) trunk axis by e, with LELB moved
     * by the same e, keeps |LSHO - LELB| and moves the whole glove upper arm by e */
    for (int k = 0; k < 3; k++) {
        s.lsho[k] += d[k];
        s.lelb[k] += d[k];
    }
    assert_int_equal(kin_com_body(&pt, &p, c), KIN_COM_OK);
    double share = p.mass[KIN_COM_UPPER_ARM] + p.mass[KIN_COM_FOREARM] * (1 - p.com[KIN_COM_FOREARM]);
    for (int k = 0; k < 3; k++)
        KT_NEAR(c[k] - c0[k], share * d[k], 1e-14);
    for (int k = 0; k < 3; k++) {
        s.lsho[k] -= d[k];
        s.lelb[k] -= d[k];
    }
    /* a point missing: no centre of mass */
    pt.lfin = NULL;
    assert_int_equal(kin_com_body(&pt, &p, c), KIN_COM_ENAN);
    pt.lfin = s.lfin;
    s.c7[0] = s.t10[0];
    s.c7[1] = s.t10[1];
    s.c7[2] = s.t10[2];
    assert_int_equal(kin_com_body(&pt, &p, c), KIN_COM_EGEOM);
}

/* A whole trial at 500 Hz: the body translated along the throw (+X) by x(t) = v t + a t^2 / 2
 * (its centre of mass's velocity along the throw is v + a t, largest at BR), the lead knee
 * bent by f(t) = 0.6 + 0.4 sin(w t) about its axis (extension velocity -0.4 w cos(w t)); the
 * legs built so that Harrington's hips and the chords reproduce the knee and ankle centres. */
static void test_trial(void **state)
{
    (void)state;
    kin_com_params p = published();
    const size_t n = 400;
    const double rate = 500.0, v = 1.2, acc = 3.0, w = 9.0;
    double *buf = calloc(n * 3 * 36, sizeof *buf);
    assert_non_null(buf);
    enum { LASI, RASI, LPSI, RPSI, LTHI, LKNE, LTIB, LANK, LHEE, LTOE, RTHI, RKNE, RTIB, RANK, RHEE, RTOE,
           LFHD, RFHD, LBHD, RBHD, C7, T10, CLAV, GHJC, RELB, REMP, RWRA, RWRB, RFIN, LSHO, LELB, LWRA, LWRB, LFIN,
           ROT, NSER };
    double *S[NSER];
    for (int k = 0; k < NSER; k++)
        S[k] = buf + (size_t)k * n * 3;
    const double PW = 0.25, PD = 0.17;
    const double hl_local[3] = {-0.24 * PD - 0.0099, 0.33 * PW + 0.0073, -0.30 * PW - 0.0109};
    pose s;
    symmetric_pose(&s);
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / rate, x = v * t + 0.5 * acc * t * t;
        double o[3] = {x, 0, 1.0}; /* mid-ASIS */
        set(S[LASI] + 3 * i, o[0], 0.125, 1.0);
        set(S[RASI] + 3 * i, o[0], -0.125, 1.0);
        set(S[LPSI] + 3 * i, o[0] - PD, 0.045, 1.0);
        set(S[RPSI] + 3 * i, o[0] - PD, -0.045, 1.0);
        double hl[3] = {o[0] + hl_local[0], hl_local[1], 1.0 + hl_local[2]};
        double hr[3] = {hl[0], -hl[1], hl[2]};
        /* lead leg: thigh straight down 0.42 m, shank bent back by f about y */
        double f = 0.6 + 0.4 * sin(w * t);
        double kl[3] = {hl[0], hl[1], hl[2] - 0.42};
        double al[3] = {kl[0] - 0.4 * sin(f), kl[1], kl[2] - 0.4 * cos(f)};
        set(S[LKNE] + 3 * i, kl[0], kl[1] + 0.05, kl[2]);
        set(S[LTHI] + 3 * i, 0.5 * (hl[0] + kl[0]), hl[1] + 0.07, 0.5 * (hl[2] + kl[2]));
        set(S[LANK] + 3 * i, al[0], al[1] + 0.035, al[2]);
        set(S[LTIB] + 3 * i, 0.5 * (kl[0] + al[0]), kl[1] + 0.07, 0.5 * (kl[2] + al[2]));
        set(S[LHEE] + 3 * i, al[0] - 0.06, al[1], al[2] - 0.04);
        set(S[LTOE] + 3 * i, al[0] + 0.15, al[1], al[2] - 0.05);
        /* rear leg straight */
        double kr[3] = {hr[0], hr[1], hr[2] - 0.42};
        set(S[RKNE] + 3 * i, kr[0], kr[1] - 0.05, kr[2]);
        set(S[RTHI] + 3 * i, hr[0], hr[1] - 0.07, hr[2] - 0.21);
        set(S[RANK] + 3 * i, kr[0], kr[1] - 0.035, kr[2] - 0.4);
        set(S[RTIB] + 3 * i, kr[0], kr[1] - 0.07, kr[2] - 0.2);
        set(S[RHEE] + 3 * i, kr[0] - 0.06, kr[1], kr[2] - 0.44);
        set(S[RTOE] + 3 * i, kr[0] + 0.15, kr[1], kr[2] - 0.45);
        /* the upper body: the symmetric pose carried along */
        double *up[] = {S[LFHD], S[RFHD], S[LBHD], S[RBHD], S[C7], S[T10], S[CLAV], S[GHJC], S[RELB], S[REMP],
                        S[RWRA], S[RWRB], S[RFIN], S[LSHO], S[LELB], S[LWRA], S[LWRB], S[LFIN]};
        double *src[] = {s.head[0], s.head[1], s.head[2], s.head[3], s.c7, s.t10, s.clav, s.ghjc, s.relb, s.remp,
                         s.rwra, s.rwrb, s.rfin, s.lsho, s.lelb, s.lwra, s.lwrb, s.lfin};
        for (size_t k = 0; k < sizeof up / sizeof up[0]; k++)
            set(up[k] + 3 * i, src[k][0] + x, src[k][1], src[k][2]);
        S[ROT][i] = -1.0 + 0.5 * cos(w * t); /* smallest (-1.5) at t = pi / w */
    }
    const size_t fp = 200, br = 300, mir = 350, pkh = 50;
    const double X[3] = {1, 0, 0};
    kin_com_trial in = {.n = n, .rate_hz = rate, .lasi = S[LASI], .rasi = S[RASI], .lpsi = S[LPSI], .rpsi = S[RPSI],
                        .lthi = S[LTHI], .lkne = S[LKNE], .ltib = S[LTIB], .lank = S[LANK], .lhee = S[LHEE],
                        .ltoe = S[LTOE], .rthi = S[RTHI], .rkne = S[RKNE], .rtib = S[RTIB], .rank = S[RANK],
                        .rhee = S[RHEE], .rtoe = S[RTOE], .lfhd = S[LFHD], .rfhd = S[RFHD], .lbhd = S[LBHD],
                        .rbhd = S[RBHD], .c7 = S[C7], .t10 = S[T10], .clav = S[CLAV], .ghjc = S[GHJC],
                        .relb = S[RELB], .remp = S[REMP], .rwra = S[RWRA], .rwrb = S[RWRB], .rfin = S[RFIN],
                        .lsho = S[LSHO], .lelb = S[LELB], .lwra = S[LWRA], .lwrb = S[LWRB], .lfin = S[LFIN],
                        .trunk_rotation = S[ROT], .rot_stride = 1, .throw_dir = X, .fp = fp, .br = br, .mir = mir,
                        .pkh = pkh};
    kin_com_result r;
    assert_int_equal(kin_com_run(&in, &p, &r), KIN_COM_OK);
    double tf = fp / rate, tb = br / rate, h = 1.0 / rate;
    KT_NEAR(r.knee_flexion_fp, 0.6 + 0.4 * sin(w * tf), 1e-9);
    KT_NEAR(r.knee_flexion_br, 0.6 + 0.4 * sin(w * tb), 1e-9);
    KT_NEAR(r.knee_ext_fp_br, 0.4 * (sin(w * tf) - sin(w * tb)), 1e-9);
    /* central differences of a sine: exact up to the factor sin(w h) / (w h) */
    double cd = sin(w * h) / (w * h);
    KT_NEAR(r.knee_ext_vel_fp, -0.4 * w * cos(w * tf) * cd, 1e-9);
    KT_NEAR(r.knee_ext_vel_br, -0.4 * w * cos(w * tb) * cd, 1e-9);
    /* the largest of the closed form over the frames fp..mir */
    double best = -INFINITY;
    for (size_t i = fp; i <= mir; i++)
        best = fmax(best, -0.4 * w * cos(w * (double)i / rate) * cd);
    KT_NEAR(r.knee_ext_vel_max, best, 1e-9);
    /* the centre of mass along the throw: the body's x(t), less the lead shank's and foot's
     * share of the ankle's move -0.4 sin f (the shank's centre at c_shank of the way from the
     * knee to the ankle, the foot riding with the ankle): central differences of that closed
     * form (one-sided at frame 0) */
    const double share = p.mass[KIN_COM_SHANK] * p.com[KIN_COM_SHANK] + p.mass[KIN_COM_FOOT];
    double xc[3], vmax = -INFINITY, vpkh = NAN;
    for (size_t i = 0; i <= br; i++) {
        for (int k = 0; k < 3; k++) {
            double t = (double)(i == 0 ? (size_t)k : i - 1 + (size_t)k) / rate;
            xc[k] = v * t + 0.5 * acc * t * t - share * 0.4 * sin(0.6 + 0.4 * sin(w * t));
        }
        double vi = i == 0 ? (-3 * xc[0] + 4 * xc[1] - xc[2]) / (2 * h) : (xc[2] - xc[0]) / (2 * h);
        vmax = fmax(vmax, vi);
        if (i == pkh)
            vpkh = vi;
    }
    KT_NEAR(r.cog_vel_max, vmax, 1e-9);
    KT_NEAR(r.cog_vel_pkh, vpkh, 1e-9);
    assert_true(fabs(vmax - (v + acc * tb)) < 0.1); /* about the body's own speed at BR */
    double rmin = INFINITY;
    for (size_t i = 0; i <= fp; i++)
        rmin = fmin(rmin, S[ROT][i]);
    KT_NEAR(r.torso_rotation_min, rmin, 1e-15);
    /* both thighs hang straight below their hip centres in an upright pelvis: every hip angle 0 */
    for (int leg = 0; leg < 2; leg++)
        for (int e = 0; e < 2; e++)
            for (int k = 0; k < 3; k++)
                KT_NEAR(r.hip[leg][e][k], 0.0, 1e-12);
    /* without the head markers: no centre of mass, the knee unchanged */
    in.lfhd = NULL;
    kin_com_result r2;
    assert_int_equal(kin_com_run(&in, &p, &r2), KIN_COM_OK);
    assert_true(isnan(r2.cog_vel_max) && isnan(r2.cog_vel_pkh));
    KT_NEAR(r2.knee_flexion_fp, r.knee_flexion_fp, 0);
    /* without pelvis markers: nothing of the legs */
    in.lasi = NULL;
    assert_int_equal(kin_com_run(&in, &p, &r2), KIN_COM_OK);
    assert_true(isnan(r2.knee_flexion_fp) && isnan(r2.knee_ext_vel_max) && isnan(r2.hip[0][0][0]) &&
                isnan(r2.hip[1][1][2]));
    KT_NEAR(r2.torso_rotation_min, rmin, 0);
    /* bad arguments */
    in.fp = br + 1;
    assert_int_equal(kin_com_run(&in, &p, &r2), KIN_COM_EARG);
    in.fp = fp;
    in.mir = n;
    assert_int_equal(kin_com_run(&in, &p, &r2), KIN_COM_EARG);
    in.mir = mir;
    p.knee_offset_m = NAN;
    assert_int_equal(kin_com_run(&in, &p, &r2), KIN_COM_EARG);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror_params),
        cmocka_unit_test(test_hjc),
        cmocka_unit_test(test_chord),
        cmocka_unit_test(test_knee_flexion),
        cmocka_unit_test(test_hip),
        cmocka_unit_test(test_body),
        cmocka_unit_test(test_trial),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
