/* test_synth.c - the synthetic pitching cohort (src/synth/synth.h):
 * - determinism: the same seed gives the same trial whatever the cohort size, the other
 *   pitch types and the thread count (files compared byte for byte);
 * - markers consistent with the ground truth: this file rebuilds the MODEL.md 2 frames from
 *   the noise-free markers with its own geometry and its own Cardan decompositions (MODEL.md
 *   3 sequences and signs) and compares every frame's 13 coordinates with the truth, for a
 *   right- and a left-hander (mirrored back) and the model trial; the truth's rates against
 *   the truth's angles (Simpson's rule);
 * - kinematic peaks in the published ranges, and the pitch-type differences, computed here
 *   from the truth of a cohort;
 * - events consistent with the signals: |Fz| crosses 20 N in the FC frame, the ball centroid
 *   sits at the hand end (WJC - L7 z_w) until BR and then flies at the pitch speed, MER and
 *   MIR are the extrema of the axial angle, the lead foot rests after contact;
 * - the model trial: a well-conditioned sphere (the existing functional GHJC fit recovers the
 *   true centre);
 * - noise, gaps, labels (Subject: prefixes, left-handed names);
 * - the files import with the existing importers (subjects, trials, C3D), and the whole
 *   import -> compute chain recovers the truth's events and angles within stated tolerances;
 * - every reachable error path (out-of-memory and thread-start failures cannot be provoked
 *   here and are not tested). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "kin/frames.h"
#include "kin/ghjc.h"
#include "synth/synth.h"

#define PI_ 3.14159265358979323846
#define DEG (PI_ / 180.0)
#define STRIDE SYNTH_POINT_STRIDE

#define assert_close(a, b, tol)                                                                       \
    do {                                                                                              \
        double a_ = (a), b_ = (b), t_ = (tol);                                                        \
        if (!(fabs(a_ - b_) <= t_))                                                                   \
            fail_msg("%s = %.12g, %s = %.12g, differ by %.3g > %.3g", #a, a_, #b, b_, fabs(a_ - b_), t_); \
    } while (0)

#define assert_between(x, lo, hi)                                                          \
    do {                                                                                   \
        double x_ = (x);                                                                   \
        if (!(x_ >= (lo) && x_ <= (hi)))                                                   \
            fail_msg("%s = %.6g outside [%.6g, %.6g]", #x, x_, (double)(lo), (double)(hi)); \
    } while (0)

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_synth_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd);
}

static synth_cohort *cohort(size_t n, unsigned mask, size_t pitches, uint64_t seed, int exact, double left)
{
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = n;
    o.type_mask = mask;
    o.pitches = pitches;
    o.seed = seed;
    o.left_fraction = left;
    if (exact) {
        o.noise_m = 0.0;
        o.gap_probability = 0.0;
    }
    synth_cohort *c;
    synth_error e;
    if (synth_cohort_alloc(&o, &c, &e) != SYNTH_OK)
        fail_msg("cohort: %s", e.message);
    return c;
}

static synth_trial *pitch(const synth_cohort *c, size_t p, int type, size_t k)
{
    synth_trial *t;
    synth_error e;
    if (synth_trial_pitch(c, p, type, k, &t, &e) != SYNTH_OK)
        fail_msg("pitch: %s", e.message);
    return t;
}

/* ---- geometry written for the test ------------------------------------------------ */

static void sub(const double a[3], const double b[3], double c[3])
{
    for (int i = 0; i < 3; i++)
        c[i] = a[i] - b[i];
}
static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross(const double a[3], const double b[3], double c[3])
{
    double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(c, r, sizeof r);
}
static void unit(double a[3])
{
    double n = sqrt(dot(a, a));
    for (int i = 0; i < 3; i++)
        a[i] /= n;
}
static void mid(const double a[3], const double b[3], double c[3])
{
    for (int i = 0; i < 3; i++)
        c[i] = 0.5 * (a[i] + b[i]);
}
/* y made normal to z and unit */
static void ortho(const double y[3], const double z[3], double out[3])
{
    double d = dot(y, z);
    for (int i = 0; i < 3; i++)
        out[i] = y[i] - d * z[i];
    unit(out);
}
/* R with columns x, y, z */
static void frame(const double x[3], const double y[3], const double z[3], double R[9])
{
    for (int i = 0; i < 3; i++) {
        R[3 * i] = x[i];
        R[3 * i + 1] = y[i];
        R[3 * i + 2] = z[i];
    }
}
/* C = A^T B */
static void tmul(const double A[9], const double B[9], double C[9])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            C[3 * r + c] = A[r] * B[c] + A[3 + r] * B[3 + c] + A[6 + r] * B[6 + c];
}
/* R = Ry(a) Rx(b) Rz(c) */
static void dec_yxz(const double R[9], double q[3])
{
    q[0] = atan2(R[2], R[8]);
    q[1] = asin(-R[5]);
    q[2] = atan2(R[3], R[4]);
}
/* R = Rx(a) Ry(b) Rz(c) */
static void dec_xyz(const double R[9], double q[3])
{
    q[0] = atan2(-R[5], R[8]);
    q[1] = asin(R[2]);
    q[2] = atan2(-R[1], R[0]);
}
static double wrap(double a)
{
    while (a > PI_)
        a -= 2 * PI_;
    while (a <= -PI_)
        a += 2 * PI_;
    return a;
}
/* Midpoint of the closest points of lines a0-a1 and b0-b1. */
static void line_mid(const double a0[3], const double a1[3], const double b0[3], const double b1[3], double m[3])
{
    double u[3], v[3], w[3];
    sub(a1, a0, u);
    sub(b1, b0, v);
    sub(a0, b0, w);
    double a = dot(u, u), b = dot(u, v), c = dot(v, v), d = dot(u, w), e = dot(v, w), den = a * c - b * b;
    double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
    for (int i = 0; i < 3; i++)
        m[i] = 0.5 * (a0[i] + s * u[i] + b0[i] + t * v[i]);
}

/* Index of the point whose bare label (after any "Subject:") is name. */
static size_t find_point(const synth_trial *t, const char *name)
{
    for (size_t i = 0; i < synth_trial_npoints(t); i++) {
        const char *l = synth_trial_label(t, i), *colon = strrchr(l, ':');
        if (!strcmp(colon ? colon + 1 : l, name))
            return i;
    }
    fail_msg("no point %s", name);
    return 0;
}

/* The label a model (right-arm) name has in a left-hander's file: L and R swapped, the
 * acromion markers by role (LSAC throwing side, RSHO glove side). */
static void lefty_name(const char *model, char out[16])
{
    if (!strcmp(model, "RSAC"))
        snprintf(out, 16, "LSAC");
    else if (!strcmp(model, "LSHO"))
        snprintf(out, 16, "RSHO");
    else if (model[0] == 'R' || model[0] == 'L')
        snprintf(out, 16, "%c%s", model[0] == 'R' ? 'L' : 'R', model + 1);
    else
        snprintf(out, 16, "%s", model);
}

/* Marker `model` of frame f, in the right-handed image (a left-hander mirrored back). */
static void marker(const synth_trial *t, int left, size_t f, const char *model, double x[3])
{
    char name[16];
    if (left)
        lefty_name(model, name);
    else
        snprintf(name, sizeof name, "%s", model);
    const double *p = synth_trial_points(t) + (f * STRIDE + find_point(t, name)) * 3;
    x[0] = p[0];
    x[1] = left ? -p[1] : p[1];
    x[2] = p[2];
}

typedef struct recon {
    double q[SYNTH_NQ];
    double L[8];
    double hand_end[3], ghjc[3], ejc[3], z_trunk[3];
} recon;

/* MODEL.md 2 frames and MODEL.md 3 angles from one frame's markers. */
static void reconstruct(const synth_trial *t, int left, size_t f, const double g_trunk[3], recon *r)
{
    double c7[3], t10[3], clav[3], strn[3], elb[3], emp[3], wra[3], wrb[3], fin[3];
    marker(t, left, f, "C7", c7);
    marker(t, left, f, "T10", t10);
    marker(t, left, f, "CLAV", clav);
    marker(t, left, f, "STRN", strn);
    marker(t, left, f, "RELB", elb);
    marker(t, left, f, "REMP", emp);
    marker(t, left, f, "RWRA", wra);
    marker(t, left, f, "RWRB", wrb);
    marker(t, left, f, "RFIN", fin);
    double O[3], X[3], Y[3], Z[3], d[3], RT[9];
    line_mid(t10, clav, c7, strn, O);
    sub(c7, t10, Z);
    unit(Z);
    sub(clav, c7, d);
    cross(Z, d, Y);
    unit(Y);
    cross(Y, Z, X);
    frame(X, Y, Z, RT);
    memcpy(r->z_trunk, Z, sizeof Z);
    for (int i = 0; i < 3; i++)
        r->ghjc[i] = O[i] + RT[3 * i] * g_trunk[0] + RT[3 * i + 1] * g_trunk[1] + RT[3 * i + 2] * g_trunk[2];
    double ejc[3], wjc[3], xh[3], yh[3], zh[3], RH[9], xf[3], yf[3], zf[3], RF[9], xw[3], yw[3], zw[3], RW[9];
    mid(elb, emp, ejc);
    mid(wra, wrb, wjc);
    memcpy(r->ejc, ejc, sizeof ejc);
    sub(r->ghjc, ejc, zh);
    unit(zh);
    sub(emp, elb, d);
    ortho(d, zh, yh);
    cross(yh, zh, xh);
    frame(xh, yh, zh, RH);
    sub(ejc, wjc, zf);
    unit(zf);
    ortho(yh, zf, yf);
    cross(yf, zf, xf);
    frame(xf, yf, zf, RF);
    sub(wjc, fin, zw);
    unit(zw);
    sub(wrb, wra, d);
    ortho(d, zw, yw);
    cross(yw, zw, xw);
    frame(xw, yw, zw, RW);
    double a[3], M[9];
    memcpy(r->q, O, sizeof O);
    dec_yxz(RT, a); /* R_T = Ry(tilt) Rx(-lean) Rz(rot), throw along +X */
    r->q[SYNTH_Q_TILT] = a[0];
    r->q[SYNTH_Q_LEAN] = -a[1];
    r->q[SYNTH_Q_ROTATION] = a[2];
    tmul(RT, RH, M); /* R_H = R_T Rx(-abd) Ry(hz) Rz(ax) */
    dec_xyz(M, a);
    r->q[SYNTH_Q_ABDUCTION] = -a[0];
    r->q[SYNTH_Q_HORIZONTAL_ABDUCTION] = a[1];
    r->q[SYNTH_Q_AXIAL] = a[2];
    tmul(RH, RF, M); /* R_F = R_H Ry(-flex) */
    r->q[SYNTH_Q_ELBOW_FLEXION] = -atan2(M[2], M[0]);
    tmul(RF, RW, M); /* R_W = R_F Ry(-wflex) Rx(dev) Rz(pron) */
    dec_yxz(M, a);
    r->q[SYNTH_Q_WRIST_FLEXION] = -a[0];
    r->q[SYNTH_Q_WRIST_DEVIATION] = a[1];
    r->q[SYNTH_Q_PRONATION] = a[2];
    sub(r->ghjc, O, d);
    r->L[0] = dot(d, Z);
    sub(clav, c7, d);
    r->L[1] = 0.5 * sqrt(dot(d, d));
    sub(elb, emp, d);
    r->L[2] = 0.5 * sqrt(dot(d, d));
    sub(r->ghjc, ejc, d);
    r->L[3] = sqrt(dot(d, d));
    sub(ejc, wjc, d);
    r->L[4] = sqrt(dot(d, d));
    sub(wra, wrb, d);
    r->L[5] = 0.5 * sqrt(dot(d, d));
    sub(wjc, fin, d);
    r->L[6] = 2.0 * sqrt(dot(d, d));
    r->L[7] = r->L[5];
    for (int i = 0; i < 3; i++)
        r->hand_end[i] = wjc[i] - r->L[6] * zw[i];
}

/* Every frame's reconstruction against the truth. */
static void check_consistency(const synth_trial *t, int left)
{
    const synth_segments *seg = synth_trial_segments(t);
    const double *q = synth_trial_q(t);
    double worst_angle = 0, worst_pos = 0, worst_len = 0;
    for (size_t f = 0; f < synth_trial_nframes(t); f++) {
        recon r;
        reconstruct(t, left, f, seg->ghjc_trunk, &r);
        for (size_t i = 0; i < SYNTH_NQ; i++) {
            double e = i < 3 ? fabs(r.q[i] - q[f * SYNTH_NQ + i]) : fabs(wrap(r.q[i] - q[f * SYNTH_NQ + i]));
            if (i < 3)
                worst_pos = fmax(worst_pos, e);
            else
                worst_angle = fmax(worst_angle, e);
        }
        for (int k = 0; k < 8; k++)
            worst_len = fmax(worst_len, fabs(r.L[k] - seg->L[k]));
    }
    assert_true(worst_angle < 1e-6);
    assert_true(worst_pos < 1e-9);
    assert_true(worst_len < 1e-9);
}

/* ---- tests --------------------------------------------------------------------------- */

static void test_messages(void **state)
{
    (void)state;
    for (int c = 0; c < SYNTH_STATUS_COUNT; c++) {
        const char *m = synth_strerror(c);
        assert_non_null(m);
        assert_true(strlen(m) > 3);
        for (int d = 0; d < c; d++)
            assert_string_not_equal(m, synth_strerror(d));
    }
    assert_string_equal(synth_strerror(SYNTH_STATUS_COUNT), "unknown synth status");
    assert_string_equal(synth_strerror(-1), "unknown synth status");
    assert_string_equal(synth_pitch_type_code(SYNTH_CH), "CH");
    assert_null(synth_pitch_type_code(SYNTH_NTYPES));
    assert_null(synth_pitch_type_code(-1));
    assert_string_equal(synth_q_name(SYNTH_Q_AXIAL), "gh_axial_rotation_rad");
    assert_null(synth_q_name(SYNTH_NQ));
}

static void test_pitch_types(void **state)
{
    (void)state;
    unsigned m = 0;
    synth_error e;
    assert_int_equal(synth_pitch_types_parse("FF,cb,Ct", &m, &e), SYNTH_OK);
    assert_int_equal(m, (1u << SYNTH_FF) | (1u << SYNTH_CB) | (1u << SYNTH_CT));
    assert_int_equal(synth_pitch_types_parse("SL", &m, &e), SYNTH_OK);
    assert_int_equal(m, 1u << SYNTH_SL);
    static const char *const bad[] = {"", "FF,", "FF,XX", "FFF", "CB,CB", ",FF"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        m = 77;
        assert_int_equal(synth_pitch_types_parse(bad[i], &m, &e), SYNTH_E_ARG);
        assert_int_equal(e.code, SYNTH_E_ARG);
        assert_int_equal(m, 77);
    }
    assert_int_equal(synth_pitch_types_parse("CB,CB", &m, &e), SYNTH_E_ARG);
    assert_non_null(strstr(e.message, "twice"));
    assert_int_equal(synth_pitch_types_parse(NULL, &m, &e), SYNTH_E_ARG);
    assert_int_equal(synth_pitch_types_parse("FF", NULL, NULL), SYNTH_E_ARG);
}

static void test_option_errors(void **state)
{
    (void)state;
    synth_options d;
    synth_options_default(&d);
    assert_int_equal(d.n_pitchers, 33);
    assert_int_equal(d.pitches, 3);
    assert_int_equal(d.type_mask, (1u << SYNTH_FF) | (1u << SYNTH_CB));
    assert_close(d.noise_m, 0.0005, 0);
    assert_int_equal(d.max_gap, 10);
    synth_cohort *c = (synth_cohort *)&d;
    synth_error e;
    assert_int_equal(synth_cohort_alloc(&d, NULL, &e), SYNTH_E_ARG);
    assert_int_equal(synth_cohort_alloc(NULL, &c, &e), SYNTH_E_ARG);
    assert_null(c);
    for (int k = 0; k < 12; k++) {
        synth_options o = d;
        switch (k) {
        case 0: o.n_pitchers = 0; break;
        case 1: o.n_pitchers = 1000; break;
        case 2: o.type_mask = 0; break;
        case 3: o.type_mask = 1u << SYNTH_NTYPES; break;
        case 4: o.pitches = 0; break;
        case 5: o.noise_m = -1e-4; break;
        case 6: o.noise_m = NAN; break;
        case 7: o.gap_probability = 1.5; break;
        case 8: o.max_gap = 1; break;
        case 9: o.left_fraction = -0.1; break;
        case 10: o.threads = -2; break;
        default: o.session_date = "2026-01-15,evil"; break;
        }
        c = (synth_cohort *)&d;
        assert_int_equal(synth_cohort_alloc(&o, &c, &e), SYNTH_E_ARG);
        assert_null(c);
        assert_int_equal(e.code, SYNTH_E_ARG);
    }
    /* max_gap does not matter without gaps */
    synth_options o = d;
    o.max_gap = 0;
    o.gap_probability = 0.0;
    o.n_pitchers = 2;
    assert_int_equal(synth_cohort_alloc(&o, &c, &e), SYNTH_OK);
    assert_int_equal(synth_cohort_npitchers(c), 2);
    assert_null(synth_cohort_pitcher(c, 2));
    assert_string_equal(synth_cohort_pitcher(c, 1)->code, "P002");
    synth_trial *t = (synth_trial *)c;
    assert_int_equal(synth_trial_pitch(c, 2, SYNTH_FF, 1, &t, &e), SYNTH_E_ARG);
    assert_null(t);
    assert_int_equal(synth_trial_pitch(c, 0, SYNTH_NTYPES, 1, &t, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_pitch(c, 0, -1, 1, &t, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_pitch(c, 0, SYNTH_FF, 0, &t, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_pitch(NULL, 0, SYNTH_FF, 1, &t, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_pitch(c, 0, SYNTH_FF, 1, NULL, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_model(c, 2, &t, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_model(NULL, 0, &t, &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_model(c, 0, NULL, &e), SYNTH_E_ARG);
    assert_int_equal(synth_cohort_write(NULL, tmpdir, NULL, &e), SYNTH_E_ARG);
    assert_int_equal(synth_cohort_write(c, "", NULL, &e), SYNTH_E_ARG);
    assert_int_equal(synth_cohort_write(c, NULL, NULL, NULL), SYNTH_E_ARG);
    assert_int_equal(synth_trial_write_c3d(NULL, "x.c3d", &e), SYNTH_E_ARG);
    assert_int_equal(synth_trial_write_truth(NULL, "x.csv", &e), SYNTH_E_ARG);
    /* I/O failures: a folder under a regular file, a file in a missing folder */
    char path[400];
    snprintf(path, sizeof path, "%s/plain", tmpdir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fclose(f);
    snprintf(path, sizeof path, "%s/plain/cohort", tmpdir);
    assert_int_equal(synth_cohort_write(c, path, NULL, &e), SYNTH_E_IO);
    assert_non_null(strstr(e.message, "plain"));
    snprintf(path, sizeof path, "%s/plain", tmpdir);
    assert_int_equal(synth_cohort_write(c, path, NULL, &e), SYNTH_E_IO);
    t = pitch(c, 0, SYNTH_FF, 1);
    snprintf(path, sizeof path, "%s/missing/x.c3d", tmpdir);
    assert_int_equal(synth_trial_write_c3d(t, path, &e), SYNTH_E_C3D);
    assert_non_null(strstr(e.message, "missing"));
    snprintf(path, sizeof path, "%s/missing/x.csv", tmpdir);
    assert_int_equal(synth_trial_write_truth(t, path, &e), SYNTH_E_IO);
    assert_int_equal(synth_trial_write_truth(t, "/dev/full", &e), SYNTH_E_IO);
    synth_trial_free(t);
    synth_trial_free(NULL);
    synth_cohort_free(c);
    synth_cohort_free(NULL);
}

static int same_trial(const synth_trial *a, const synth_trial *b)
{
    size_t n = synth_trial_nframes(a);
    if (n != synth_trial_nframes(b) || synth_trial_nanalog(a) != synth_trial_nanalog(b))
        return 0;
    size_t np = n * STRIDE * 3, nq = n * SYNTH_NQ, na = n * synth_trial_analog_per_frame(a) * synth_trial_nanalog(a);
    const double *pa = synth_trial_points(a), *pb = synth_trial_points(b);
    for (size_t i = 0; i < np; i++)
        if (!(pa[i] == pb[i] || (isnan(pa[i]) && isnan(pb[i]))))
            return 0;
    return !memcmp(synth_trial_q(a), synth_trial_q(b), nq * sizeof(double)) &&
           !memcmp(synth_trial_qdot(a), synth_trial_qdot(b), nq * sizeof(double)) &&
           !memcmp(synth_trial_analog(a), synth_trial_analog(b), na * sizeof(float)) &&
           !memcmp(synth_trial_events(a), synth_trial_events(b), sizeof(synth_events));
}

static int same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb)
            same = 0;
        if (ca == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

static void test_determinism(void **state)
{
    (void)state;
    synth_cohort *a = cohort(3, 1u << SYNTH_FF, 2, 17, 0, 0.15);
    synth_cohort *b = cohort(5, (1u << SYNTH_FF) | (1u << SYNTH_CH), 3, 17, 0, 0.15);
    synth_cohort *d = cohort(3, 1u << SYNTH_FF, 2, 18, 0, 0.15);
    assert_memory_equal(synth_cohort_pitcher(a, 2), synth_cohort_pitcher(b, 2), sizeof(synth_pitcher));
    synth_trial *ta = pitch(a, 2, SYNTH_FF, 2), *tb = pitch(b, 2, SYNTH_FF, 2), *ta2 = pitch(a, 2, SYNTH_FF, 2);
    synth_trial *td = pitch(d, 2, SYNTH_FF, 2), *tk = pitch(a, 2, SYNTH_FF, 1);
    assert_true(same_trial(ta, tb));
    assert_true(same_trial(ta, ta2));
    assert_false(same_trial(ta, td));
    assert_false(same_trial(ta, tk));
    synth_trial_free(ta);
    synth_trial_free(tb);
    synth_trial_free(ta2);
    synth_trial_free(td);
    synth_trial_free(tk);
    synth_cohort_free(b);
    synth_cohort_free(d);
    synth_cohort_free(a);

    /* The files do not depend on the thread count. */
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 3;
    o.type_mask = (1u << SYNTH_CB) | (1u << SYNTH_SL);
    o.pitches = 1;
    o.seed = 5;
    o.emg = 1;
    o.gap_probability = 0.3;
    char d1[300], d2[300];
    snprintf(d1, sizeof d1, "%s/det1", tmpdir);
    snprintf(d2, sizeof d2, "%s/det2/nested", tmpdir);
    synth_summary s1, s2;
    synth_error e;
    o.threads = 1;
    assert_int_equal(synth_cohort_alloc(&o, &a, &e), SYNTH_OK);
    assert_int_equal(synth_cohort_write(a, d1, &s1, &e), SYNTH_OK);
    synth_cohort_free(a);
    o.threads = 3;
    assert_int_equal(synth_cohort_alloc(&o, &a, &e), SYNTH_OK);
    assert_int_equal(synth_cohort_write(a, d2, &s2, &e), SYNTH_OK);
    assert_int_equal(s1.pitch_trials, 6);
    assert_int_equal(s1.model_trials, 3);
    assert_int_equal(s1.pitchers, 3);
    assert_true(s1.c3d_bytes > 9 * 100000ull);
    assert_int_equal(s1.c3d_bytes, s2.c3d_bytes);
    static const char *const files[] = {"subjects.csv", "trials.csv", "truth/trials_truth.csv",
                                        "c3d/P002/P002_CB_01.c3d", "c3d/P003/P003_SL_01.c3d",
                                        "c3d/P001/P001_model.c3d", "truth/P002_SL_01.csv"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char p1[400], p2[400];
        snprintf(p1, sizeof p1, "%s/%s", d1, files[i]);
        snprintf(p2, sizeof p2, "%s/%s", d2, files[i]);
        if (!same_file(p1, p2))
            fail_msg("%s differs between 1 and 3 threads", files[i]);
    }
    /* Writing again over the same folder gives the same bytes. */
    assert_int_equal(synth_cohort_write(a, d2, &s2, &e), SYNTH_OK);
    char p1[400], p2[400];
    snprintf(p1, sizeof p1, "%s/c3d/P003/P003_CB_01.c3d", d1);
    snprintf(p2, sizeof p2, "%s/c3d/P003/P003_CB_01.c3d", d2);
    assert_true(same_file(p1, p2));
    synth_cohort_free(a);
}

static void test_markers_match_truth(void **state)
{
    (void)state;
    /* all right-handed, then all left-handed: the same mechanics, mirrored */
    synth_cohort *r = cohort(2, 0x1f, 1, 11, 1, 0.0), *l = cohort(2, 0x1f, 1, 11, 1, 1.0);
    for (int type = 0; type < SYNTH_NTYPES; type++) {
        synth_trial *tr = pitch(r, type % 2, type, 1), *tl = pitch(l, type % 2, type, 1);
        assert_false(synth_cohort_pitcher(r, 0)->left);
        assert_true(synth_cohort_pitcher(l, 0)->left);
        check_consistency(tr, 0);
        check_consistency(tl, 1);
        /* the left-hander is the mirror image: the throwing elbow is on the +Y side */
        size_t f = synth_trial_events(tr)->br;
        const double *pr = synth_trial_points(tr) + (f * STRIDE + find_point(tr, "RELB")) * 3;
        const double *pl = synth_trial_points(tl) + (f * STRIDE + find_point(tl, "LELB")) * 3;
        assert_close(pl[1], -pr[1], 1e-12);
        assert_close(pl[0], pr[0], 1e-12);
        assert_memory_equal(synth_trial_q(tr), synth_trial_q(tl), synth_trial_nframes(tr) * SYNTH_NQ * sizeof(double));
        synth_trial_free(tr);
        synth_trial_free(tl);
    }
    synth_trial *m;
    synth_error e;
    assert_int_equal(synth_trial_model(l, 1, &m, &e), SYNTH_OK);
    check_consistency(m, 1);
    synth_trial_free(m);
    synth_cohort_free(r);
    synth_cohort_free(l);
}

/* The truth's rates integrate to the truth's angles: q[f+1] - q[f-1] against Simpson's
 * rule over the rates, whose error is h^5 q^(5) / 90 - tiny against a wrong derivative. */
static void test_rates_match_angles(void **state)
{
    (void)state;
    synth_cohort *c = cohort(3, (1u << SYNTH_FF) | (1u << SYNTH_CB), 1, 3, 1, 0.15);
    for (size_t p = 0; p < 3; p++) {
        synth_trial *t = pitch(c, p, p == 1 ? SYNTH_CB : SYNTH_FF, 1);
        const double *q = synth_trial_q(t), *qd = synth_trial_qdot(t);
        double h = 1.0 / synth_trial_rate(t), worst = 0;
        for (size_t f = 1; f + 1 < synth_trial_nframes(t); f++)
            for (size_t i = 0; i < SYNTH_NQ; i++) {
                double dq = q[(f + 1) * SYNTH_NQ + i] - q[(f - 1) * SYNTH_NQ + i];
                double simpson = h / 3.0 * (qd[(f - 1) * SYNTH_NQ + i] + 4 * qd[f * SYNTH_NQ + i] + qd[(f + 1) * SYNTH_NQ + i]);
                worst = fmax(worst, fabs(dq - simpson));
            }
        /* The quadrature's own error at the sharpest bumps (internal rotation at 100 rad/s,
         * the end of elbow extension) stays under 8e-4 rad over the two steps; a rate 1 %
         * wrong anywhere it exceeds 12.5 rad/s, or of the wrong sign or unit, leaves more. */
        if (!(worst < 1e-3))
            fail_msg("pitcher %zu: Simpson residual %.3g rad", p, worst);
        synth_trial_free(t);
    }
    synth_cohort_free(c);
}

typedef struct peaks {
    double mer, ir, ir_t, ext, trunk_rot, fc_br, pct, pron_br, abd_br, speed, release;
} peaks;

static void trial_peaks(const synth_trial *t, peaks *k)
{
    const double *q = synth_trial_q(t), *qd = synth_trial_qdot(t);
    const synth_events *ev = synth_trial_events(t);
    size_t n = synth_trial_nframes(t), irf = 0;
    k->ir = k->ext = k->trunk_rot = -INFINITY;
    k->mer = INFINITY;
    for (size_t f = 0; f < n; f++) {
        if (qd[f * SYNTH_NQ + SYNTH_Q_AXIAL] > k->ir) {
            k->ir = qd[f * SYNTH_NQ + SYNTH_Q_AXIAL];
            irf = f;
        }
        k->ext = fmax(k->ext, -qd[f * SYNTH_NQ + SYNTH_Q_ELBOW_FLEXION]);
        k->trunk_rot = fmax(k->trunk_rot, qd[f * SYNTH_NQ + SYNTH_Q_ROTATION]);
        k->mer = fmin(k->mer, q[f * SYNTH_NQ + SYNTH_Q_AXIAL]);
    }
    k->mer /= DEG;
    k->ir /= DEG;
    k->ext /= DEG;
    k->trunk_rot /= DEG;
    k->ir_t = (double)irf / synth_trial_rate(t);
    k->release = ev->release_s;
    k->fc_br = ev->release_s - ev->foot_contact_s;
    k->pct = (double)(ev->br - ev->fc) / (double)(ev->mir - ev->fc);
    k->pron_br = q[ev->br * SYNTH_NQ + SYNTH_Q_PRONATION] / DEG;
    k->abd_br = q[ev->br * SYNTH_NQ + SYNTH_Q_ABDUCTION] / DEG;
    k->speed = synth_trial_ball_speed(t);
}

static void test_published_ranges(void **state)
{
    (void)state;
    const size_t np = 24;
    synth_cohort *c = cohort(np, 0x1f, 1, 2026, 1, 0.15);
    double sum[SYNTH_NTYPES][4] = {{0}}; /* speed, peak IR velocity, pronation at BR, ext */
    double fc_br = 0, pct = 0, ext = 0, lag = 0;
    for (size_t p = 0; p < np; p++)
        for (int type = 0; type < SYNTH_NTYPES; type++) {
            synth_trial *t = pitch(c, p, type, 1);
            peaks k;
            trial_peaks(t, &k);
            assert_between(k.mer, -180.0, -165.0);       /* maximal external rotation 165-180 deg */
            assert_between(k.ir, 4500.0, 7000.0);        /* internal-rotation velocity */
            assert_true(k.ir_t > k.release - 0.5 / 250); /* ... peaking after release */
            assert_between(k.ext, 1900.0, 2900.0);       /* elbow extension velocity about 2,400 */
            assert_between(k.trunk_rot, 900.0, 1500.0);  /* upper trunk rotation velocity */
            assert_between(k.fc_br, 0.12, 0.17);         /* foot contact to release about 0.145 s */
            assert_between(k.pct, 0.65, 0.80);           /* release at 65-80 % of FC-MIR */
            assert_between(k.abd_br, 75.0, 110.0);       /* abduction about 90 deg at release */
            assert_between(k.speed, 29.0, 43.0);
            sum[type][0] += k.speed / np;
            sum[type][1] += k.ir / np;
            sum[type][2] += k.pron_br / np;
            sum[type][3] += k.ext / np;
            fc_br += k.fc_br / (np * SYNTH_NTYPES);
            pct += k.pct / (np * SYNTH_NTYPES);
            ext += k.ext / (np * SYNTH_NTYPES);
            lag += (k.ir_t - k.release) / (np * SYNTH_NTYPES);
            synth_trial_free(t);
        }
    assert_between(fc_br, 0.135, 0.155);
    assert_between(pct, 0.69, 0.76);
    assert_between(ext, 2150.0, 2600.0);
    assert_between(lag, 0.001, 0.012);
    /* pitch types: FF fastest, CB slowest; CB and CH with slower arms; CB supinated and CH
     * pronated at release relative to FF */
    assert_between(sum[SYNTH_FF][0], 36.0, 41.0);
    assert_true(sum[SYNTH_CB][0] < sum[SYNTH_CH][0] && sum[SYNTH_CB][0] < sum[SYNTH_SL][0]);
    assert_true(sum[SYNTH_SL][0] < sum[SYNTH_CT][0] && sum[SYNTH_CH][0] < sum[SYNTH_CT][0]);
    assert_true(sum[SYNTH_CT][0] < sum[SYNTH_FF][0]);
    assert_between(sum[SYNTH_FF][0] - sum[SYNTH_CB][0], 3.5, 6.5); /* about 11 mph */
    assert_true(sum[SYNTH_CB][1] < sum[SYNTH_FF][1] - 150.0);
    assert_true(sum[SYNTH_CH][1] < sum[SYNTH_FF][1] - 300.0);
    assert_true(sum[SYNTH_CH][3] < sum[SYNTH_FF][3] - 100.0);
    assert_true(sum[SYNTH_CB][2] < sum[SYNTH_FF][2] - 20.0);
    assert_true(sum[SYNTH_CH][2] > sum[SYNTH_FF][2] + 5.0);
    synth_cohort_free(c);
}

static void test_anthropometrics(void **state)
{
    (void)state;
    synth_cohort *c = cohort(181, 1, 1, 9, 1, 0.15);
    double h = 0, m = 0, left = 0, n = 181;
    for (size_t i = 0; i < 181; i++) {
        const synth_pitcher *p = synth_cohort_pitcher(c, i);
        assert_between(p->height_m, 1.70, 2.05);
        assert_between(p->mass_kg / (p->height_m * p->height_m), 21.4, 31.1);
        assert_between(p->upper_arm_m / p->height_m, 0.17, 0.205);
        assert_between(p->forearm_m / p->height_m, 0.13, 0.16);
        assert_between(p->elbow_width_m, 0.055, 0.10);
        assert_between(p->age_years, 18.0, 23.0);
        h += p->height_m / n;
        m += p->mass_kg / n;
        left += p->left / n;
    }
    assert_between(h, 1.84, 1.90);
    assert_between(m, 84.0, 96.0);
    assert_between(left, 0.09, 0.22);
    synth_cohort_free(c);
}

static double dist3(const double *a, const double *b)
{
    double d[3];
    sub(a, b, d);
    return sqrt(dot(d, d));
}

static void test_events_match_signals(void **state)
{
    (void)state;
    synth_cohort *c = cohort(4, (1u << SYNTH_FF) | (1u << SYNTH_CB), 2, 77, 1, 0.3);
    for (size_t p = 0; p < 4; p++)
        for (int type = 0; type < 2; type++) {
            synth_trial *t = pitch(c, p, type, 2);
            int left = synth_cohort_pitcher(c, p)->left;
            const synth_events *ev = synth_trial_events(t);
            size_t n = synth_trial_nframes(t), apf = synth_trial_analog_per_frame(t), na = synth_trial_nanalog(t);
            const double *q = synth_trial_q(t);
            /* FC: the frame of the first |Fz| sample above 20 N; the force then stays up */
            assert_int_equal(apf, 4);
            assert_int_equal(na, 6);
            assert_string_equal(synth_trial_analog_label(t, 2), "Fz1");
            assert_null(synth_trial_analog_label(t, 6));
            const float *an = synth_trial_analog(t);
            size_t k = 0;
            while (fabsf(an[k * na + 2]) <= 20.0f)
                k++;
            assert_int_equal(k / apf, ev->fc);
            assert_close((double)k / 1000.0, ev->foot_contact_s, 0.0011);
            for (size_t j = k; j < k + 500 && j < n * apf; j++)
                assert_true(fabsf(an[j * na + 2]) > 20.0f);
            assert_true(an[(k + 60) * na + 2] > 1.2 * 9.81 * synth_cohort_pitcher(c, p)->mass_kg);
            /* BR: the ball centroid is the hand end until release, then flies at the speed */
            const double *pts = synth_trial_points(t);
            size_t b1 = find_point(t, "BALL1"), b2 = find_point(t, "BALL2");
            double dist[2000];
            assert_true(n < 2000);
            for (size_t f = 0; f < n; f++) {
                recon r;
                reconstruct(t, left, f, synth_trial_segments(t)->ghjc_trunk, &r);
                double cen[3];
                mid(pts + (f * STRIDE + b1) * 3, pts + (f * STRIDE + b2) * 3, cen);
                if (left)
                    cen[1] = -cen[1];
                dist[f] = isnan(cen[0]) ? NAN : dist3(cen, r.hand_end);
            }
            for (size_t f = 0; f < ev->br; f++)
                assert_true(dist[f] < 1e-9);
            assert_true(dist[ev->br] > 1e-6);
            for (size_t f = ev->br + 1; f < ev->br + 10; f++)
                assert_true(dist[f] > dist[f - 1]);
            double c1[3], c2[3];
            mid(pts + ((ev->br + 2) * STRIDE + b1) * 3, pts + ((ev->br + 2) * STRIDE + b2) * 3, c1);
            mid(pts + ((ev->br + 3) * STRIDE + b1) * 3, pts + ((ev->br + 3) * STRIDE + b2) * 3, c2);
            assert_close(dist3(c1, c2) * 250.0, synth_trial_ball_speed(t), 0.002 * synth_trial_ball_speed(t));
            assert_true(ev->release_s < (double)ev->br / 250.0 && ev->release_s >= (double)(ev->br - 1) / 250.0);
            assert_true(isnan(pts[((n - 1) * STRIDE + b1) * 3])); /* out of the capture volume */
            /* MODEL.md 7's BR rule on these signals: the first frame 5 cm past the median of
             * the 20 frames before MER - at most a few frames after the release */
            size_t br_rule = ev->mer;
            while (!(dist[br_rule] > 0.05))
                br_rule++;
            assert_true(br_rule >= ev->br && br_rule <= ev->br + 4);
            /* MER and MIR: the extrema of the axial angle in their windows, not on the edge */
            for (size_t f = ev->fc; f <= ev->br; f++)
                assert_true(q[f * SYNTH_NQ + SYNTH_Q_AXIAL] >= q[ev->mer * SYNTH_NQ + SYNTH_Q_AXIAL]);
            assert_true(ev->mer > ev->fc && ev->mer < ev->br);
            for (size_t f = ev->br + 1; f <= ev->br + 25; f++)
                assert_true(q[f * SYNTH_NQ + SYNTH_Q_AXIAL] <= q[ev->mir * SYNTH_NQ + SYNTH_Q_AXIAL]);
            assert_true(ev->mir > ev->br + 1 && ev->mir < ev->br + 25);
            /* the leg lift comes before contact; the lead foot rests from contact on */
            assert_true(ev->leg_lift_s < ev->foot_contact_s - 0.3 && ev->leg_lift_s > 0.3);
            /* no body marker below the floor */
            for (size_t f = 0; f < n; f++)
                for (size_t m = 0; m < 39; m++)
                    assert_true(pts[(f * STRIDE + m) * 3 + 2] > 0.0);
            double heel0[3], toe0[3], heel[3];
            marker(t, left, ev->fc + 1, "LHEE", heel0);
            marker(t, left, ev->fc + 1, "LTOE", toe0);
            assert_true(heel0[2] > 0.0 && toe0[2] > 0.0 && toe0[0] > heel0[0]);
            for (size_t f = ev->fc + 1; f < n; f++) {
                marker(t, left, f, "LHEE", heel);
                assert_true(dist3(heel, heel0) < 1e-9);
            }
            synth_trial_free(t);
        }
    synth_cohort_free(c);
}

static void test_model_trial(void **state)
{
    (void)state;
    synth_cohort *c = cohort(2, 1, 1, 31, 1, 0.0);
    synth_trial *t;
    synth_error e;
    assert_int_equal(synth_trial_model(c, 1, &t, &e), SYNTH_OK);
    assert_int_equal(synth_trial_kind(t), SYNTH_KIND_MODEL);
    assert_string_equal(synth_trial_name(t), "P002_model");
    assert_int_equal(synth_trial_npoints(t), 39);
    assert_null(synth_trial_label(t, 39));
    assert_int_equal(synth_trial_nanalog(t), 0);
    size_t n = synth_trial_nframes(t);
    assert_int_equal(n, 1000);
    double *saa = malloc(n * 3 * sizeof *saa), *sac = malloc(n * 3 * sizeof *sac), *spc = malloc(n * 3 * sizeof *spc),
           *ejc = malloc(n * 3 * sizeof *ejc);
    assert_non_null(saa && sac && spc && ejc);
    double cov[9] = {0}, mean[3] = {0};
    const synth_segments *seg = synth_trial_segments(t);
    for (size_t f = 0; f < n; f++) {
        recon r;
        reconstruct(t, 0, f, seg->ghjc_trunk, &r);
        assert_close(dist3(r.ghjc, r.ejc), seg->L[3], 1e-9); /* the EJC on the sphere */
        marker(t, 0, f, "RSAA", saa + 3 * f);
        marker(t, 0, f, "RSAC", sac + 3 * f);
        marker(t, 0, f, "RSPC", spc + 3 * f);
        memcpy(ejc + 3 * f, r.ejc, 3 * sizeof(double));
        for (int i = 0; i < 3; i++)
            mean[i] += r.ejc[i] / (double)n;
    }
    for (size_t f = 0; f < n; f++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                cov[3 * i + j] += (ejc[3 * f + i] - mean[i]) * (ejc[3 * f + j] - mean[j]) / (double)n;
    /* well conditioned: the elbow spreads over a wide cap in every direction (smallest
     * eigenvalue via the characteristic polynomial's trigonometric solution) */
    double p1 = cov[1] * cov[1] + cov[2] * cov[2] + cov[5] * cov[5], qm = (cov[0] + cov[4] + cov[8]) / 3.0;
    double p2 = (cov[0] - qm) * (cov[0] - qm) + (cov[4] - qm) * (cov[4] - qm) + (cov[8] - qm) * (cov[8] - qm) + 2 * p1;
    double pp = sqrt(p2 / 6.0), B[9];
    for (int i = 0; i < 9; i++)
        B[i] = (cov[i] - (i % 4 == 0 ? qm : 0.0)) / pp;
    double detB = B[0] * (B[4] * B[8] - B[5] * B[7]) - B[1] * (B[3] * B[8] - B[5] * B[6]) + B[2] * (B[3] * B[7] - B[4] * B[6]);
    double phi = acos(fmax(-1.0, fmin(1.0, detB / 2.0))) / 3.0;
    double eig_min = qm + 2 * pp * cos(phi + 2.0 * PI_ / 3.0);
    assert_true(sqrt(eig_min) > 0.03); /* m: at least 3 cm of spread along the weakest axis */
    /* the pipeline's functional fit finds the true centre */
    kin_ghjc_fit fit;
    assert_int_equal(kin_ghjc_functional(saa, sac, spc, ejc, n, NULL, &fit), 0);
    kin_frames_frame cl;
    assert_int_equal(kin_ghjc_cluster_frame(saa, sac, spc, NULL, &cl), 0);
    double g[3];
    assert_int_equal(kin_ghjc_place(&cl, fit.centre, g), 0);
    recon r0;
    reconstruct(t, 0, 0, seg->ghjc_trunk, &r0);
    assert_true(dist3(g, r0.ghjc) < 1e-6);
    assert_close(fit.radius, seg->L[3], 1e-6);
    free(saa);
    free(sac);
    free(spc);
    free(ejc);
    synth_trial_free(t);
    synth_cohort_free(c);
}

static void test_noise_gaps_labels(void **state)
{
    (void)state;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 2;
    o.type_mask = 1u << SYNTH_CT;
    o.pitches = 1;
    o.seed = 4;
    o.left_fraction = 1.0;
    o.subject_prefix = 1;
    o.emg = 1;
    o.gap_probability = 0.5;
    synth_cohort *noisy, *exact = cohort(2, 1u << SYNTH_CT, 1, 4, 1, 1.0);
    synth_error e;
    assert_int_equal(synth_cohort_alloc(&o, &noisy, &e), SYNTH_OK);
    synth_trial *tn = pitch(noisy, 1, SYNTH_CT, 1), *te = pitch(exact, 1, SYNTH_CT, 1);
    assert_memory_equal(synth_trial_q(tn), synth_trial_q(te), synth_trial_nframes(te) * SYNTH_NQ * sizeof(double));
    size_t n = synth_trial_nframes(tn), cnt = 0, gapped = 0, b1 = find_point(tn, "BALL1");
    double s = 0, s2 = 0;
    for (size_t m = 0; m < synth_trial_npoints(tn); m++) {
        size_t run = 0, runs = 0;
        for (size_t f = 0; f < n; f++) {
            const double *a = synth_trial_points(tn) + (f * STRIDE + m) * 3, *b = synth_trial_points(te) + (f * STRIDE + m) * 3;
            if (isnan(a[0])) {
                assert_true(isnan(a[1]) && isnan(a[2]));
                if (m < 39 || !isnan(b[0]))
                    run++;
                continue;
            }
            if (run) {
                assert_true(run >= 1 && run <= 9); /* shorter than max_gap = 10 */
                runs++;
                run = 0;
            }
            for (int k = 0; k < 3; k++) {
                s += a[k] - b[k];
                s2 += (a[k] - b[k]) * (a[k] - b[k]);
                cnt++;
            }
        }
        assert_int_equal(run, 0); /* no gap reaches the trial's end */
        if (m >= b1)
            assert_int_equal(runs, 0); /* the ball is never lost in flight range */
        assert_true(runs <= 1);
        gapped += runs;
    }
    double mean = s / (double)cnt, sd = sqrt(s2 / (double)cnt - mean * mean);
    assert_close(sd, 0.0005, 0.00002);
    assert_close(mean, 0.0, 0.00002);
    assert_between((double)gapped, 8.0, 31.0); /* binomial(39, 0.5) */
    /* labels: Subject: prefixes and a left-hander's names */
    assert_string_equal(synth_trial_label(tn, find_point(tn, "LEMP")), "P002:LEMP");
    find_point(tn, "LSAC");
    find_point(tn, "RSHO");
    find_point(tn, "RUPA");
    find_point(tn, "LLOA");
    assert_string_equal(synth_trial_name(tn), "P002_CT_01");
    assert_int_equal(synth_trial_nanalog(tn), 10);
    assert_string_equal(synth_trial_analog_label(tn, 6), "Biceps");
    assert_string_equal(synth_trial_analog_label(tn, 9), "PecMajor");
    /* EMG follows the model's muscle forces (src/synth/synth_emg.h; tests/test_synth_emg.c
     * checks all four against dyn_lagrange_inverse).  Biceps loudest in deceleration (after
     * BR), quiet before the pitch, still holds: its element is a spring stretched as the
     * elbow extends.  "Triceps loudest in acceleration" does not: the model's triceps
     * shortens as the elbow extends, so its tension falls from MER to BR.  That check is
     * replaced by the envelope of each elbow element against its tension in closed form,
     * MODEL.md 5's law of cosines (l = sqrt(L4^2 + i^2 +- 2 L4 i cos flexion), i = 0.02 m,
     * rest 0.27 m x L4 / 0.30 m, K1 + K2 = F_max (1 / 0.5 + 1 / 0.1) / rest, mu = F_max /
     * v_max, v_max = 10 rest / s, Hill factor), which needs no dynamics engine. */
    const synth_events *ev = synth_trial_events(tn);
    const float *an = synth_trial_analog(tn);
    double bi_dec = 0, bi_pre = 0;
    for (size_t k = 20; k < 100; k++)
        bi_pre += an[k * 10 + 6] * an[k * 10 + 6] / 80.0;
    for (size_t k = ev->br * 4 + 4; k < ev->br * 4 + 36; k++)
        bi_dec += an[k * 10 + 6] * an[k * 10 + 6] / 32.0;
    assert_true(bi_dec > 20.0 * bi_pre);
    const double L4 = synth_trial_segments(tn)->L[3], ins = 0.02, rest = 0.27 * L4 / 0.30;
    for (int m = 0; m < 2; m++) {
        double sgn = m == 0 ? 1.0 : -1.0; /* biceps in front of the hinge, triceps behind */
        double *env = malloc(n * sizeof *env), *ten = malloc(n * sizeof *ten);
        assert_non_null(env);
        assert_non_null(ten);
        for (size_t f = 0; f < n; f++) {
            double phi = synth_trial_q(tn)[f * SYNTH_NQ + SYNTH_Q_ELBOW_FLEXION];
            double phid = synth_trial_qdot(tn)[f * SYNTH_NQ + SYNTH_Q_ELBOW_FLEXION];
            double l = sqrt(L4 * L4 + ins * ins + sgn * 2.0 * L4 * ins * cos(phi));
            double ld = -sgn * L4 * ins * sin(phi) * phid / l, vmax = 10.0 * rest, v = fabs(ld) / vmax;
            double alpha = ld < 0 ? (v <= 1 ? (1 - v) / (1 + v / 0.25) : 0.0) : 1.8 - 0.8 / (1 + v / 0.17);
            ten[f] = (l - rest) / rest * (1 / 0.5 + 1 / 0.1) + alpha * ld / vmax; /* / F_max */
            /* the frame's RMS over 32 analog samples (8 frames) centred on it */
            size_t lo = 4 * f >= 14 ? 4 * f - 14 : 0, hi = 4 * f + 18 < 4 * n ? 4 * f + 18 : 4 * n;
            double sq = 0;
            for (size_t k = lo; k < hi; k++)
                sq += (double)an[k * 10 + 6 + m] * an[k * 10 + 6 + m];
            env[f] = sqrt(sq / (double)(hi - lo));
        }
        double me = 0, mt = 0, see = 0, stt = 0, set = 0;
        for (size_t f = 0; f < n; f++) {
            me += env[f] / (double)n;
            mt += ten[f] / (double)n;
        }
        for (size_t f = 0; f < n; f++) {
            see += (env[f] - me) * (env[f] - me);
            stt += (ten[f] - mt) * (ten[f] - mt);
            set += (env[f] - me) * (ten[f] - mt);
        }
        /* test_synth_emg.c derives about 0.95-0.99 from the carrier and the window */
        double r = set / sqrt(see * stt);
        if (!(r > 0.9))
            fail_msg("%s envelope vs closed-form tension: r = %.4f", m ? "triceps" : "biceps", r);
        free(env);
        free(ten);
    }
    synth_trial_free(tn);
    synth_trial_free(te);
    synth_cohort_free(noisy);
    synth_cohort_free(exact);
}

/* ---- the files through the importers and the kinematics stage ------------------------ */

static long long q_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

static double q_double(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    double v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

static void test_import_and_compute(void **state)
{
    (void)state;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 3;
    o.type_mask = (1u << SYNTH_FF) | (1u << SYNTH_CB);
    o.pitches = 1;
    o.left_fraction = 0.5;
    o.emg = 1;
    o.subject_prefix = 1;
    o.threads = 2;
    synth_cohort *c = NULL;
    synth_error e;
    size_t lefties = 0;
    /* the first seed from 12 on whose three pitchers throw with both hands */
    for (o.seed = 12; o.seed < 40 && !(lefties >= 1 && lefties <= 2); o.seed++) {
        synth_cohort_free(c);
        assert_int_equal(synth_cohort_alloc(&o, &c, &e), SYNTH_OK);
        lefties = 0;
        for (size_t i = 0; i < 3; i++)
            lefties += (size_t)synth_cohort_pitcher(c, i)->left;
    }
    assert_true(lefties >= 1 && lefties <= 2);
    char dir[300], path[400];
    snprintf(dir, sizeof dir, "%s/cohort", tmpdir);
    synth_summary sum;
    assert_int_equal(synth_cohort_write(c, dir, &sum, &e), SYNTH_OK);
    snprintf(path, sizeof path, "%s/pitchlab.db", tmpdir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    size_t rows;
    snprintf(path, sizeof path, "%s/subjects.csv", dir);
    assert_int_equal(ingest_subjects_csv(db, path, &rows, &err), PL_OK);
    assert_int_equal(rows, 3);
    snprintf(path, sizeof path, "%s/trials.csv", dir);
    assert_int_equal(ingest_trials_csv(db, path, &rows, &err), PL_OK);
    assert_int_equal(rows, 9);
    FILE *devnull = fopen("/dev/null", "w");
    ingest_options io = {.msg = devnull, .jobs = 2};
    ingest_stats st;
    char *paths[] = {dir};
    assert_int_equal(ingest_c3d(db, paths, 1, &io, &st, &err), PL_OK);
    assert_int_equal(st.imported, 9);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE session_id IS NOT NULL"), 9);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE kind = 'model'"), 3);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE pitch_type = 'CB' AND pitch_number = 1"), 3);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial t JOIN session s ON s.id = t.session_id "
                               "JOIN pitcher p ON p.id = s.pitcher_id WHERE p.throws = 'L'"),
                     (long long)(3 * lefties));
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker WHERE model_name IS NULL"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker m JOIN trial t ON t.id = m.trial_id "
                               "WHERE t.kind = 'pitch'"), 6 * 41);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker WHERE subject IS NULL OR subject NOT LIKE 'P00_'"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM analog_channel"), 6 * 10);
    assert_int_equal(q_int(db, "SELECT count(*) FROM force_platform WHERE type = 2"), 6);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error"), 0);
    assert_close(q_double(db, "SELECT max(height_m) FROM anthropometrics"),
                 fmax(synth_cohort_pitcher(c, 0)->height_m,
                      fmax(synth_cohort_pitcher(c, 1)->height_m, synth_cohort_pitcher(c, 2)->height_m)),
                 1e-4);
    /* the stored samples are the generated markers (float mm, back in metres) */
    synth_trial *t = pitch(c, 1, SYNTH_CB, 1);
    sqlite3_stmt *sq;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT m.samples, m.bare_label FROM marker m JOIN trial t ON "
                                            "t.id = m.trial_id WHERE t.path LIKE '%P002_CB_01.c3d' ORDER BY m.idx",
                                        -1, &sq, NULL),
                     SQLITE_OK);
    size_t idx = 0, n = synth_trial_nframes(t);
    while (sqlite3_step(sq) == SQLITE_ROW) {
        const void *sb = sqlite3_column_blob(sq, 0);
        size_t sbytes = (size_t)sqlite3_column_bytes(sq, 0);
        assert_int_equal(blob_count(sb, sbytes, 4), n * 4);
        float *blob = malloc(n * 4 * sizeof *blob);
        assert_non_null(blob);
        assert_int_equal(blob_decode_f32(sb, sbytes, n * 4, blob), BLOB_OK);
        const char *l = synth_trial_label(t, idx), *colon = strchr(l, ':');
        assert_string_equal((const char *)sqlite3_column_text(sq, 1), colon + 1);
        for (size_t f = 0; f < n; f++) {
            const double *x = synth_trial_points(t) + (f * STRIDE + idx) * 3;
            if (isnan(x[0])) {
                assert_true(blob[4 * f + 3] < 0);
                continue;
            }
            for (int k = 0; k < 3; k++)
                assert_close(blob[4 * f + k], x[k], 2e-6);
        }
        free(blob);
        idx++;
    }
    sqlite3_finalize(sq);
    assert_int_equal(idx, 41);
    /* the per-frame truth file holds the same truth (9 decimals) */
    snprintf(path, sizeof path, "%s/truth/P002_CB_01.csv", dir);
    FILE *tf = fopen(path, "r");
    assert_non_null(tf);
    char line[4096];
    assert_non_null(fgets(line, sizeof line, tf));
    size_t commas = 0;
    for (char *ch = line; *ch; ch++)
        commas += *ch == ',';
    assert_int_equal(commas, 1 + 2 * SYNTH_NQ);
    assert_non_null(strstr(line, "gh_axial_rotation_rad_per_s"));
    size_t fr = 0;
    while (fgets(line, sizeof line, tf)) {
        char *p = line, *end;
        assert_int_equal(strtol(p, &end, 10), (long)fr);
        p = end + 1;
        assert_close(strtod(p, &end), (double)fr / 250.0, 1e-9);
        for (size_t i = 0; i < 2 * SYNTH_NQ; i++) {
            p = end + 1;
            double v = strtod(p, &end), want = i < SYNTH_NQ ? synth_trial_q(t)[fr * SYNTH_NQ + i]
                                                             : synth_trial_qdot(t)[fr * SYNTH_NQ + i - SYNTH_NQ];
            assert_close(v, want, 6e-10);
        }
        fr++;
    }
    fclose(tf);
    assert_int_equal(fr, n);
    synth_trial_free(t);

    /* the kinematics stage: events and angles against the truth */
    compute_kin_options co = {.jobs = 2, .msg = devnull};
    compute_kin_stats cs;
    assert_int_equal(compute_kin(db, &co, &cs, &err), PL_OK);
    assert_int_equal(cs.computed, 9);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics WHERE ghjc_method = 'functional'"), 9);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics WHERE mirrored = 1"), (long long)(3 * lefties));
    snprintf(path, sizeof path, "%s/truth/trials_truth.csv", dir);
    assert_int_equal(ingest_table_csv(db, "truth", path, &rows, &err), PL_OK);
    assert_int_equal(rows, 9);
    static const char *const diff =
        "SELECT %s(abs(e.frame - CASE e.event WHEN 'FC' THEN x.fc_frame WHEN 'MER' THEN x.mer_frame "
        "WHEN 'BR' THEN x.br_frame ELSE x.mir_frame END)) FROM trial_event e JOIN trial t ON t.id = e.trial_id "
        "JOIN truth x ON t.path LIKE '%%/' || x.file WHERE e.event = '%s'";
    char sql[800];
    static const char *const evs[4] = {"FC", "BR", "MER", "MIR"};
    static const long long tol[4] = {0, 2, 3, 3}; /* frames: the plate is exact; filtering moves the rest */
    for (int i = 0; i < 4; i++) {
        snprintf(sql, sizeof sql, diff, "count", evs[i]);
        assert_int_equal(q_int(db, sql), 6);
        snprintf(sql, sizeof sql, diff, "max", evs[i]);
        if (q_int(db, sql) > tol[i])
            fail_msg("%s off by %lld frames", evs[i], q_int(db, sql));
    }
    /* segment lengths within 1 mm (functional GHJC, 0.5 mm noise), 2 mm for the forearm,
     * whose 15 Hz filtered ends cut the chord of the fastest arc */
    static const char *const lens[] = {"L1_m", "L2_m", "L3_m", "L4_m", "L5_m", "L6_m", "L7_m"};
    for (size_t i = 0; i < sizeof lens / sizeof lens[0]; i++) {
        snprintf(sql, sizeof sql, "SELECT max(abs(k.%s - x.%s)) FROM trial_kinematics k JOIN trial t ON "
                                  "t.id = k.trial_id JOIN truth x ON t.path LIKE '%%/' || x.file", lens[i], lens[i]);
        double worst = q_double(db, sql);
        if (!(worst < (i == 4 ? 2e-3 : 1e-3)))
            fail_msg("%s off by %.3g m", lens[i], worst);
    }
    /* angles at release within 3 deg, and at MER the axial angle within 3 deg */
    assert_true(q_double(db, "SELECT max(abs(e.gh_rotation * 57.29577951308232 - x.mer_deg)) FROM trial_event e "
                             "JOIN trial t ON t.id = e.trial_id JOIN truth x ON t.path LIKE '%/' || x.file "
                             "WHERE e.event = 'MER'") < 3.0);
    /* the full-rate angles from FC to MIR: the slow ones to a fraction of a degree; the
     * fastest (axial rotation at 100 rad/s, elbow, wrist) lose their peaks to the 15 Hz
     * filter of MODEL.md 6, hence the wider bounds (RMS, deg) */
    static const double rms_tol[SYNTH_NQ] = {0, 0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 6.0, 4.0, 4.0, 4.0, 4.0};
    for (size_t pi = 0; pi < 3; pi++)
        for (int type = 0; type < 2; type++) {
            synth_trial *tt = pitch(c, pi, type, 1);
            const synth_events *ev = synth_trial_events(tt);
            snprintf(sql, sizeof sql, "SELECT k.q, k.ghjc_trunk_x_m, k.ghjc_trunk_y_m, k.ghjc_trunk_z_m FROM "
                                      "trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%%/%s.c3d'",
                     synth_trial_name(tt));
            assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &sq, NULL), SQLITE_OK);
            assert_int_equal(sqlite3_step(sq), SQLITE_ROW);
            size_t nf = synth_trial_nframes(tt);
            const void *kb = sqlite3_column_blob(sq, 0);
            size_t kbytes = (size_t)sqlite3_column_bytes(sq, 0);
            assert_int_equal(blob_count(kb, kbytes, 8), nf * SYNTH_NQ);
            double *kq = malloc(nf * SYNTH_NQ * sizeof *kq);
            assert_non_null(kq);
            assert_int_equal(blob_decode(kb, kbytes, nf * SYNTH_NQ, kq), BLOB_OK);
            const double *g = synth_trial_segments(tt)->ghjc_trunk;
            for (int k = 0; k < 3; k++)
                assert_close(sqlite3_column_double(sq, 1 + k), g[k], 2e-3);
            const double *tq = synth_trial_q(tt);
            for (size_t i = 0; i < SYNTH_NQ; i++) {
                double ss = 0, worst = 0;
                for (size_t f = ev->fc; f <= ev->mir; f++) {
                    double dlt = kq[f * SYNTH_NQ + i] - tq[f * SYNTH_NQ + i];
                    ss += dlt * dlt;
                    worst = fmax(worst, fabs(dlt));
                }
                double rms = sqrt(ss / (double)(ev->mir - ev->fc + 1));
                if (i < 3 ? !(worst < 1e-3) : !(rms / DEG < rms_tol[i]))
                    fail_msg("%s: %s off by %.3g (rms), %.3g (max)", synth_trial_name(tt), synth_q_name(i), rms, worst);
            }
            sqlite3_finalize(sq);
            free(kq);
            synth_trial_free(tt);
        }
    db_close(db);
    fclose(devnull);
    synth_cohort_free(c);
}

/* --c3d-events: Foot Strike on the lead side at FC, Ball Release on the throwing side at
 * BR, as the importer stores them (0-based frames). */
static void test_c3d_events(void **state)
{
    (void)state;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 2;
    o.type_mask = 1u << SYNTH_SL;
    o.pitches = 1;
    o.left_fraction = 0.5;
    o.c3d_events = 1;
    synth_cohort *c = NULL;
    synth_error e;
    size_t lefties = 0;
    for (o.seed = 12; o.seed < 40 && lefties != 1; o.seed++) {
        synth_cohort_free(c);
        assert_int_equal(synth_cohort_alloc(&o, &c, &e), SYNTH_OK);
        lefties = (size_t)synth_cohort_pitcher(c, 0)->left + (size_t)synth_cohort_pitcher(c, 1)->left;
    }
    assert_int_equal(lefties, 1);
    char path[400];
    snprintf(path, sizeof path, "%s/events.db", tmpdir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    char dir[300];
    snprintf(dir, sizeof dir, "%s/events", tmpdir);
    assert_int_equal(mkdir(dir, 0777), 0);
    synth_trial *t[3];
    for (size_t p = 0; p < 2; p++) {
        t[p] = pitch(c, p, SYNTH_SL, 1);
        snprintf(path, sizeof path, "%s/%s.c3d", dir, synth_trial_name(t[p]));
        assert_int_equal(synth_trial_write_c3d(t[p], path, &e), SYNTH_OK);
    }
    assert_int_equal(synth_trial_model(c, 0, &t[2], &e), SYNTH_OK);
    snprintf(path, sizeof path, "%s/%s.c3d", dir, synth_trial_name(t[2]));
    assert_int_equal(synth_trial_write_c3d(t[2], path, &e), SYNTH_OK);
    FILE *devnull = fopen("/dev/null", "w");
    ingest_options io = {.msg = devnull, .jobs = 1};
    ingest_stats st;
    char *paths[] = {dir};
    assert_int_equal(ingest_c3d(db, paths, 1, &io, &st, &err), PL_OK);
    assert_int_equal(st.imported, 3);
    assert_int_equal(q_int(db, "SELECT count(*) FROM event WHERE source = 'EVENT'"), 4); /* none in the model trial */
    for (size_t p = 0; p < 2; p++) {
        const synth_events *ev = synth_trial_events(t[p]);
        int left = synth_cohort_pitcher(c, p)->left;
        char sql[400];
        snprintf(sql, sizeof sql, "SELECT e.frame FROM event e JOIN trial t ON t.id = e.trial_id WHERE e.source = "
                                  "'EVENT' AND e.label = 'Foot Strike' AND e.context = '%s' AND t.path LIKE '%%%s.c3d'",
                 left ? "Right" : "Left", synth_trial_name(t[p]));
        assert_int_equal(q_int(db, sql), (long long)ev->fc);
        snprintf(sql, sizeof sql, "SELECT e.frame FROM event e JOIN trial t ON t.id = e.trial_id WHERE e.source = "
                                  "'EVENT' AND e.label = 'Ball Release' AND e.context = '%s' AND t.path LIKE '%%%s.c3d'",
                 left ? "Left" : "Right", synth_trial_name(t[p]));
        assert_int_equal(q_int(db, sql), (long long)ev->br);
    }
    for (size_t i = 0; i < 3; i++)
        synth_trial_free(t[i]);
    db_close(db);
    fclose(devnull);
    synth_cohort_free(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_messages),
        cmocka_unit_test(test_pitch_types),
        cmocka_unit_test(test_option_errors),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_markers_match_truth),
        cmocka_unit_test(test_rates_match_angles),
        cmocka_unit_test(test_published_ranges),
        cmocka_unit_test(test_anthropometrics),
        cmocka_unit_test(test_events_match_signals),
        cmocka_unit_test(test_model_trial),
        cmocka_unit_test(test_noise_gaps_labels),
        cmocka_unit_test(test_import_and_compute),
        cmocka_unit_test(test_c3d_events),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
