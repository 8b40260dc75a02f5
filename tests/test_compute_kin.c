/* test_compute_kin.c - the kinematics stage end to end (src/compute/compute_kin.c; MODEL.md 1-3, 6, 7):
 * C3D trials whose markers this file places by its own geometry from analytic joint-angle
 * functions (a pitch-like motion), written with the C3D writer, imported with ingest_c3d,
 * computed, and the stored rows compared with the analytic functions:
 *   - angles (filter off) within 1e-6 rad, velocities within the rounding bound of central
 *     differences; events at the analytic frames; the pitch cycle and its percentages;
 *   - 1 mm marker noise with the 15 Hz filter: angles and velocities within the bounds
 *     derived at noise_bounds();
 *   - the export CSV's columns and values;
 *   - a left-handed pitcher (the mirrored trial) gives the right-hander's angles;
 *   - a 5-frame gap (filled) and a 40-frame gap (left NULL, counted);
 *   - bad input in one batch (a missing marker, markers of the wrong map, no foot contact,
 *     a marker jumping 1 m): reported per trial, the rest computes, nothing partial stored;
 *   - a session marker map; the functional GHJC from the session's range-of-motion trial;
 *   - skip when unchanged, recompute when a parameter changed, --force.
 *
 * Rotations are composed here from elementary rotations written in this file, not with
 * cardan.c, so the expected angles are independent of the code under test. */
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

#include "c3d_write.h"
#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "kin_testutil.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define RATE 250.0
#define NF 200
#define APF 4              /* analog samples per frame */
#define FC_SAMPLE 302      /* first analog sample above threshold: FC = frame 75 */
#define FC_FRAME 75
#define BR_FRAME 130       /* the ball leaves the hand here */
#define NMK 14             /* markers written: 12 body + 2 ball */

/* ---- geometry written for the test --------------------------------------------------- */

typedef struct { double m[9]; } mat;

static mat rot(int axis, double a)
{
    double c = cos(a), s = sin(a);
    mat r = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
    int i = (axis + 1) % 3, k = (axis + 2) % 3;
    r.m[3 * i + i] = c;
    r.m[3 * i + k] = -s;
    r.m[3 * k + i] = s;
    r.m[3 * k + k] = c;
    return r;
}

static mat mmul(mat a, mat b)
{
    mat c;
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            c.m[3 * r + k] = a.m[3 * r] * b.m[k] + a.m[3 * r + 1] * b.m[3 + k] + a.m[3 * r + 2] * b.m[6 + k];
    return c;
}

/* p = o + R v */
static void place(const double o[3], mat R, const double v[3], double p[3])
{
    for (int r = 0; r < 3; r++)
        p[r] = o[r] + R.m[3 * r] * v[0] + R.m[3 * r + 1] * v[1] + R.m[3 * r + 2] * v[2];
}

static void axis_of(mat R, int c, double a[3])
{
    for (int r = 0; r < 3; r++)
        a[r] = R.m[3 * r + c];
}

static double logistic(double t, double a, double b) { return 1.0 / (1.0 + exp(-(t - a) / b)); }
static double gauss(double t, double c, double s) { return exp(-((t - c) / s) * ((t - c) / s)); }

/* The analytic motion: angle k (0..9 = tilt, lean, rotation, abd, hz, ax, flex, wflex, dev,
 * pron) at time t.  Kind 0: the pitch (external rotation past -185 deg, internal-rotation
 * velocity above 6,000 deg/s); kind 1: a slow motion (every angle below 3 Hz), for the noise
 * test; kind 2: a range-of-motion trial (trunk still, the arm swinging); kind 3: standing still. */
static double angle(int kind, int k, double t)
{
    if (kind == 2 || kind == 3) {
        static const double c[10] = {0.1, 0.05, -0.3, 0.9, 0.2, -0.2, 0.6, 0.1, 0.05, 0.3};
        if (kind == 3)
            return c[k];
        if (k == 3)
            return 0.9 + 0.8 * sin(2 * PI * 1.3 * t);
        if (k == 4)
            return 0.2 + 0.8 * sin(2 * PI * 1.1 * t + 1.0);
        if (k == 5)
            return -0.2 + 0.5 * sin(2 * PI * 1.7 * t);
        return c[k];
    }
    if (kind == 1) {
        static const double a0[10] = {0.2, 0.1, -0.8, 1.4, 0.3, -0.9, 1.2, 0.2, 0.05, 0.4};
        return a0[k] + 0.3 * sin(2 * PI * (0.7 + 0.2 * k) * t + k);
    }
    switch (k) {
    case 0: return 0.2 + 0.4 * logistic(t, 0.45, 0.06);
    case 1: return 0.1 + 0.3 * logistic(t, 0.50, 0.05);
    case 2: return -1.5 + 1.8 * logistic(t, 0.42, 0.05);
    case 3: return 1.5 + 0.2 * sin(3 * t);
    case 4: return 0.3 + 0.4 * sin(4 * t + 0.3) - 0.5 * logistic(t, 0.5, 0.04);
    case 5: return -0.5236 - 2.85 * gauss(t, 0.50, 0.04) + 2.618 * gauss(t, 0.535, 0.02);
    case 6: return 1.6 - 1.3 * logistic(t, 0.52, 0.015);
    case 7: return 0.3 * sin(5 * t);
    case 8: return 0.1 * sin(6 * t + 1);
    default: return 0.4 + 0.5 * sin(4 * t);
    }
}

static void trunk_origin(int kind, double t, double o[3])
{
    o[0] = kind >= 2 ? -0.1 : -0.15 + 0.3 * t;
    o[1] = 0.0;
    o[2] = 0.15;
}

/* Trunk-frame marker positions: the lines T10-CLAV and C7-STRN cross at the origin, so the
 * trunk origin is (0, 0, 0) in T; Z = C7 - T10 is the trunk's z, CLAV lies anterior. */
static const double T10_T[3] = {-0.08, 0, -0.10}, C7_T[3] = {-0.08, 0, 0.20}, CLAV_T[3] = {0.176, 0, 0.22},
                    STRN_T[3] = {0.048, 0, -0.12}, RSAC_T[3] = {0.0, -0.19, 0.17},
                    RSAA_T[3] = {-0.04, -0.21, 0.16}, RSPC_T[3] = {-0.09, -0.13, 0.15},
                    GHJC_FIXED_T[3] = {0.01, -0.19, 0.12};
#define L4 0.30
#define L5 0.26
#define EPI 0.05    /* half the epicondyle distance */
#define STY 0.06    /* half the styloid distance (wide: the float32 rounding of the markers turns the hand by ~ 6e-8 m / STY) */
#define FIN 0.12    /* WJC to RFIN */
#define GHJC_FACTOR 0.17

enum { K_C7, K_T10, K_CLAV, K_STRN, K_RSAA, K_RSAC, K_RSPC, K_RELB, K_REMP, K_RWRA, K_RWRB, K_RFIN, K_BALL1, K_BALL2 };
static const char *const right_labels[NMK] = {"C7",   "T10",  "CLAV", "STRN", "RSAA", "RSAC", "RSPC",
                                              "RELB", "REMP", "RWRA", "RWRB", "RFIN", "BALL1", "BALL2"};
static const char *const left_labels[NMK] = {"C7",   "T10",  "CLAV", "STRN", "LSAA", "LSHO", "LSPC",
                                             "LELB", "LEMP", "LWRA", "LWRB", "LFIN", "BALL1", "BALL2"};
/* Driveline OpenBiomechanics / Plug-in Gait labels of the same markers, with a subject
 * prefix and in lower case as some exports write them; no shoulder cluster (RSAA, RSPC). */
static const char *const obp_right_labels[NMK] = {"P9:c7",   "P9:t10",  "P9:clav", "P9:strn", NULL,  "P9:rsho",
                                                  NULL,      "P9:relb", "P9:rmelb", "P9:rwra", "P9:rwrb",
                                                  "P9:rfin", "P9:ball1", "P9:ball2"};
static const char *const obp_left_labels[NMK] = {"P9:c7",   "P9:t10",  "P9:clav", "P9:strn", NULL,  "P9:lsho",
                                                 NULL,      "P9:lelb", "P9:lmelb", "P9:lwra", "P9:lwrb",
                                                 "P9:lfin", "P9:ball1", "P9:ball2"};
static const char *const lab_labels[NMK] = {"M01", "M02", "M03", "M04", "M05", "M06", "M07",
                                            "M08", "M09", "M10", "M11", "M12", "M13", "M14"};

/* The markers of frame i (metres, lab) from the analytic angles.  ghjc_fixed: the GHJC is
 * GHJC_FIXED_T in the trunk (the functional case); else it is where the offset rule puts it:
 * GHJC = RSAC - f d Z_T with d = |RSAC - EJC| and EJC = GHJC - L4 z_h, so
 * (1 - f^2) d^2 - 2 f L4 (Z_T . z_h) d - L4^2 = 0, whose positive root is taken. */
static void markers_at(int kind, size_t i, int ghjc_fixed, double p[NMK][3], double gh_out[3])
{
    double t = (double)i / RATE, a[10], o[3];
    for (int k = 0; k < 10; k++)
        a[k] = angle(kind, k, t);
    trunk_origin(kind, t, o);
    mat RT = mmul(mmul(rot(1, a[0]), rot(0, -a[1])), rot(2, a[2]));
    place(o, RT, C7_T, p[K_C7]);
    place(o, RT, T10_T, p[K_T10]);
    place(o, RT, CLAV_T, p[K_CLAV]);
    place(o, RT, STRN_T, p[K_STRN]);
    place(o, RT, RSAA_T, p[K_RSAA]);
    place(o, RT, RSAC_T, p[K_RSAC]);
    place(o, RT, RSPC_T, p[K_RSPC]);
    mat RH = mmul(mmul(mmul(RT, rot(0, -a[3])), rot(1, a[4])), rot(2, a[5]));
    double zh[3], yh[3], Z[3], gh[3], ejc[3];
    axis_of(RH, 2, zh);
    axis_of(RH, 1, yh);
    axis_of(RT, 2, Z);
    if (ghjc_fixed) {
        place(o, RT, GHJC_FIXED_T, gh);
    } else {
        double c = Z[0] * zh[0] + Z[1] * zh[1] + Z[2] * zh[2], f = GHJC_FACTOR;
        double d = L4 * (f * c + sqrt(f * f * c * c + 1 - f * f)) / (1 - f * f);
        for (int r = 0; r < 3; r++)
            gh[r] = p[K_RSAC][r] - f * d * Z[r];
    }
    for (int r = 0; r < 3; r++) {
        ejc[r] = gh[r] - L4 * zh[r];
        p[K_RELB][r] = ejc[r] - EPI * yh[r];
        p[K_REMP][r] = ejc[r] + EPI * yh[r];
    }
    if (gh_out)
        memcpy(gh_out, gh, sizeof gh);
    mat RF = mmul(RH, rot(1, -a[6]));
    double zf[3], wjc[3];
    axis_of(RF, 2, zf);
    for (int r = 0; r < 3; r++)
        wjc[r] = ejc[r] - L5 * zf[r];
    mat RW = mmul(mmul(mmul(RF, rot(1, -a[7])), rot(0, a[8])), rot(2, a[9]));
    double zw[3], yw[3], xw[3];
    axis_of(RW, 2, zw);
    axis_of(RW, 1, yw);
    axis_of(RW, 0, xw);
    for (int r = 0; r < 3; r++) {
        p[K_RWRA][r] = wjc[r] - STY * yw[r];
        p[K_RWRB][r] = wjc[r] + STY * yw[r];
        p[K_RFIN][r] = wjc[r] - FIN * zw[r];
    }
    /* The ball sits at the hand end WJC - L7 z_w (L7 = 2 FIN) until BR_FRAME, then leaves
     * along the lab X axis, 8 cm away at once and 10 cm further each frame. */
    double away = (int)i >= BR_FRAME ? 0.08 + 0.10 * (double)((int)i - BR_FRAME) : 0.0;
    for (int r = 0; r < 3; r++) {
        double end = wjc[r] - 2 * FIN * zw[r] + (r == 0 ? away : 0.0);
        p[K_BALL1][r] = end + 0.03 * xw[r];
        p[K_BALL2][r] = end - 0.03 * xw[r];
    }
}

/* The lead heel: lifted to 0.40 m by frame 30 (the leg lift), then carried 0.8 m forward and
 * down, landing at t = 0.30 s (smootherstep: position, speed and acceleration continuous),
 * still afterwards.  The toe rides TOE_OFFSET ahead of it, so both have one speed. */
static const double TOE_OFFSET[3] = {0.20, 0.0, 0.03};
static double smoother(double u) { return u <= 0 ? 0 : u >= 1 ? 1 : u * u * u * (u * (6 * u - 15) + 10); }
static void foot_at(size_t i, double h[3])
{
    double t = (double)i / RATE, lift = 30 / RATE, land = 0.30;
    double u = (t - lift) / (land - lift);
    h[0] = 0.3 + 0.8 * smoother(u);
    h[1] = 0.25;
    h[2] = t < lift ? 0.05 + 0.35 * smoother(t / lift) : 0.05 + 0.35 * (1 - smoother(u));
}

/* The lower body of the `lower` trials.  Pelvis P = Ry(tilt) Rx(-lean) Rz(rot(t)) (the
 * trunk's sequence, throw along +X), moving forward; the rear ankle stays, the lead ankle
 * rides the heel of foot_at; the lead knee peaks at 0.5 + 0.2 m at t = 0.1 s (frame 25). */
#define PEL_TILT 0.13
#define PEL_LEAN (-0.07)
static double pelvis_rotation(double t) { return -1.2 + 1.7 * logistic(t, 0.36, 0.05); }
static const double RANK_LAB[3] = {0.05, -0.18, 0.08}, LANK_OFFSET[3] = {0.06, 0.02, 0.03};
enum { L_LASI, L_RASI, L_LPSI, L_RPSI, L_RANK, L_LANK, L_LKNE, NLOW };
static const char *const lower_labels[NLOW] = {"LASI", "RASI", "LPSI", "RPSI", "RANK", "LANK", "LKNE"};
static const char *const lower_left_labels[NLOW] = {"RASI", "LASI", "RPSI", "LPSI", "LANK", "RANK", "RKNE"};
static void lower_at(size_t i, double p[NLOW][3])
{
    double t = (double)i / RATE;
    mat R = mmul(mmul(rot(1, PEL_TILT), rot(0, -PEL_LEAN)), rot(2, pelvis_rotation(t)));
    const double o[3] = {0.35 + 0.5 * smoother(t / 0.8), 0.0, 0.95};
    const double v[4][3] = {{0, 0.12, 0}, {0, -0.12, 0}, {-0.16, 0.045, 0}, {-0.16, -0.045, 0}};
    for (int k = 0; k < 4; k++)
        place(o, R, v[k], p[k]);
    double h[3];
    foot_at(i, h);
    for (int r = 0; r < 3; r++) {
        p[L_RANK][r] = RANK_LAB[r];
        p[L_LANK][r] = h[r] + LANK_OFFSET[r];
    }
    p[L_LKNE][0] = 0.3 + 0.5 * t;
    p[L_LKNE][1] = 0.25;
    p[L_LKNE][2] = 0.5 + 0.2 * gauss(t, 0.1, 0.04);
}

/* The `lower` plates (z up), storing the force on the plate: minus the ground reaction force.  Rear (plate 0): 650 N vertical and 120 N
 * push-off toward +X until analog sample 200, fading out by sample 400 (cosine); lead
 * (plate 1): the ground reaction force (-300, 80, 1500) N times smoother((k - 290) / 60). */
#define LEAD_FZ 1500.0
#define LEAD_K0 290.0
#define LEAD_RAMP 60.0
static double rear_weight(size_t k) { return k < 200 ? 1.0 : k >= 400 ? 0.0 : 0.5 * (1 + cos(PI * ((double)k - 200) / 200)); }
static double lead_weight(size_t k) { return smoother(((double)k - LEAD_K0) / LEAD_RAMP); }
/* The lead plate's calibration (type 4): F = 2 raw on the diagonal, Fz also 0.1 raw Fx. */
static const float LOWER_CAL[36] = {2, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0.1f, 0, 2, 0, 0, 0,
                                    0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1};

/* ---- writing trials -------------------------------------------------------------------- */

typedef struct synth {
    int kind;            /* angle() kind */
    int left;            /* mirror Y and write left_labels */
    int lab_names;       /* write lab_labels (for a marker map) */
    int ghjc_fixed;
    int plate;           /* write a force plate */
    double noise_m;      /* Gaussian noise on every coordinate */
    int omit;            /* marker index not written, or -1 */
    int jump_frame;      /* frame at which RFIN is displaced 1 m, or -1 */
    int gap5, gap40;     /* RWRA missing at frames 40..44; RELB missing at 150..189 */
    int no_ball;         /* write no ball markers */
    int two_plates;      /* a rear-foot plate loaded throughout, then the lead-foot plate */
    int fc_event, release_event; /* C3D events at FC_FRAME + 3 and BR_FRAME + 2, or 0 */
    int extra_rsho;      /* also write an "RSHO" label (another name of RSAC) */
    int rot90;           /* turn the whole scene +90 deg about lab Z (the throw along +Y) */
    int feet;            /* write the lead foot's LHEE and LTOE (foot_at) */
    int no_cluster;      /* leave out RSAA and RSPC */
    int obp;             /* write obp_*_labels (no cluster) and OBP's extra upper-arm and forearm markers */
    int lower;           /* write the pelvis, ankle and knee markers of lower_at and the two plates above */
    size_t frames;
    double rate;
} synth;

static synth synth_default(void)
{
    synth s = {.kind = 0, .plate = 1, .omit = -1, .jump_frame = -1, .frames = NF, .rate = RATE};
    return s;
}

static unsigned long long rng_state = 88172645463325252ull;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return ((double)(rng_state >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void) { return sqrt(-2 * log(urand())) * cos(2 * PI * urand()); }

static void write_trial(const char *path, const synth *s)
{
    size_t nf = s->frames;
    float *pts = calloc(nf * (NMK + 3 + NLOW) * 4, sizeof *pts);
    float *an = calloc(nf * APF * 14, sizeof *an);
    assert_non_null(pts);
    assert_non_null(an);
    const char *labels[NMK + 3 + NLOW];
    size_t np = 0;
    int slot[NMK];
    for (int m = 0; m < NMK; m++) {
        slot[m] = -1;
        if (m == s->omit || (s->no_ball && m >= K_BALL1) ||
            ((s->no_cluster || s->obp) && (m == K_RSAA || m == K_RSPC)))
            continue;
        slot[m] = (int)np;
        labels[np++] = s->obp ? (s->left ? obp_left_labels[m] : obp_right_labels[m])
                       : s->lab_names ? lab_labels[m] : s->left ? left_labels[m] : right_labels[m];
    }
    /* OBP's upper-arm and forearm markers (RUPA, RFRM -> RLOA): known names the model does not
     * use, written at the elbow so that they are real samples. */
    size_t upa = np;
    if (s->obp) {
        labels[np++] = s->left ? "P9:lupa" : "P9:rupa";
        labels[np++] = s->left ? "P9:lfrm" : "P9:rfrm";
    }
    size_t rsho = np;
    if (s->extra_rsho)
        labels[np++] = "RSHO";
    size_t low = np;
    for (int k = 0; s->lower && k < NLOW; k++)
        labels[np++] = s->left ? lower_left_labels[k] : lower_labels[k];
    size_t heel = np;
    if (s->feet) {
        labels[np++] = "LHEE";
        labels[np++] = "LTOE";
    }
    for (size_t i = 0; i < nf; i++) {
        double p[NMK][3];
        markers_at(s->kind, i, s->ghjc_fixed, p, NULL);
        if ((int)i == s->jump_frame)
            p[K_RFIN][2] += 1.0;
        for (int m = 0; m < NMK; m++) {
            if (slot[m] < 0)
                continue;
            float *q = &pts[(i * np + (size_t)slot[m]) * 4];
            int missing = (s->gap5 && m == K_RWRA && i >= 40 && i < 45) || (s->gap40 && m == K_RELB && i >= 150 && i < 190);
            if (s->rot90) {
                double x = p[m][0];
                p[m][0] = -p[m][1];
                p[m][1] = x;
            }
            for (int r = 0; r < 3; r++) {
                double v = p[m][r] + (s->noise_m > 0 ? s->noise_m * nrand() : 0.0);
                if (r == 1 && s->left)
                    v = -v;
                q[r] = missing ? 0.0f : (float)(1000.0 * v);
            }
            q[3] = missing ? -1.0f : 0.5f;
        }
        if (s->extra_rsho)
            memcpy(&pts[(i * np + rsho) * 4], &pts[(i * np + (size_t)slot[K_RSAC]) * 4], 4 * sizeof(float));
        for (size_t k = 0; s->obp && k < 2; k++)
            memcpy(&pts[(i * np + upa + k) * 4], &pts[(i * np + (size_t)slot[K_RELB]) * 4], 4 * sizeof(float));
        if (s->feet) {
            double hp[3];
            foot_at(i, hp);
            for (int r = 0; r < 3; r++) {
                pts[(i * np + heel) * 4 + (size_t)r] = (float)(1000.0 * hp[r]);
                pts[(i * np + heel + 1) * 4 + (size_t)r] = (float)(1000.0 * (hp[r] + TOE_OFFSET[r]));
            }
            pts[(i * np + heel) * 4 + 3] = pts[(i * np + heel + 1) * 4 + 3] = 0.5f;
        }
        if (s->lower) {
            double lp[NLOW][3];
            lower_at(i, lp);
            for (int k = 0; k < NLOW; k++) {
                float *q = &pts[(i * np + low + (size_t)k) * 4];
                for (int r = 0; r < 3; r++)
                    q[r] = (float)(1000.0 * (s->left && r == 1 ? -lp[k][r] : lp[k][r]));
                q[3] = 0.5f;
            }
        }
        size_t nch = s->lower ? 14 : s->two_plates ? 12 : 6;
        for (size_t k = 0; k < APF; k++) {
            size_t sample = i * APF + k;
            /* Fz, z axis down; with two plates the rear foot stands on the first from the start. */
            if (s->two_plates)
                an[sample * nch + 2] = -650.0f;
            if (s->lower) {
                /* Rear: type 3, the force split over Fx12 Fx34 and the four Fz sensors.  Lead:
                 * type 4, raw channels that LOWER_CAL turns into (300, -80, -1500) wl. */
                double wr = rear_weight(sample), wl = lead_weight(sample);
                float *a = &an[sample * nch];
                a[0] = (float)(-120.0 * wr * 0.4);
                a[1] = (float)(-120.0 * wr * 0.6);
                for (int q = 0; q < 4; q++)
                    a[4 + q] = (float)(-650.0 * wr * 0.1 * (q + 1));
                double raw0 = 300.0 * wl / 2, raw1 = -80.0 * wl / 2;
                a[8] = (float)raw0;
                a[9] = (float)(s->left ? -raw1 : raw1); /* a mirrored scene's lateral force */
                a[10] = (float)((-LEAD_FZ * wl - 0.1 * (double)a[8]) / 2);
                continue;
            }
            an[sample * nch + (s->two_plates ? 8 : 2)] = sample >= FC_SAMPLE ? -812.5f : -3.0f;
        }
    }
    static const char *const alabels[14] = {"Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1",
                                            "Fx2", "Fy2", "Fz2", "Mx2", "My2", "Mz2", "A13", "A14"};
    c3dw_force_plate fp[2];
    memset(fp, 0, sizeof fp);
    for (int k = 0; k < 2; k++) {
        fp[k].type = 2;
        fp[k].n_channels = 6;
        for (int c = 0; c < 6; c++)
            fp[k].channel[c] = 6 * k + c + 1;
        if (s->lower) {
            fp[k].type = k == 0 ? 3 : 4;
            fp[k].n_channels = k == 0 ? 8 : 6;
            for (int c = 0; c < (int)fp[k].n_channels; c++)
                fp[k].channel[c] = 8 * k + c + 1;
            fp[k].cal_matrix = k == 1 ? LOWER_CAL : NULL;
        }
        float corners[4][3] = {{600, 300, 0}, {0, 300, 0}, {0, -300, 0}, {600, -300, 0}};
        for (int c = 0; c < 4; c++)
            corners[c][0] += 700.0f * (float)k;
        memcpy(fp[k].corners, corners, sizeof corners);
    }
    c3dw_event ev[2];
    size_t nev = 0;
    if (s->fc_event)
        ev[nev++] = (c3dw_event){.label = "Foot Strike", .context = s->left ? "Right" : "Left",
                                 .time = (FC_FRAME + 3) / RATE};
    if (s->release_event)
        ev[nev++] = (c3dw_event){.label = "Ball Release", .context = "General", .time = (BR_FRAME + 2) / RATE};
    c3dw_trial t = {.point_rate = s->rate, .n_frames = nf, .n_points = np, .point_labels = labels,
                    .point_units = "mm", .points = pts};
    if (s->plate) {
        t.n_analog = s->lower ? 14 : s->two_plates ? 12 : 6;
        t.analog_samples = APF;
        t.analog_labels = alabels;
        t.analog = an;
        t.n_force_plates = s->two_plates || s->lower ? 2 : 1;
        t.force_plates = fp;
    }
    t.n_events = nev;
    t.events = ev;
    c3dw_error e;
    if (c3dw_write_file(&t, path, 0, &e) != 0)
        fail_msg("writing %s: %s", path, e.message);
    free(pts);
    free(an);
}

/* ---- database helpers -------------------------------------------------------------------- */

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_compute_kin_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd);
}

static FILE *quiet(void)
{
    static FILE *devnull;
    if (!devnull)
        devnull = fopen("/dev/null", "w");
    return devnull;
}

/* A fresh folder and database named `name` under the test's temporary folder. */
static sqlite3 *fresh(const char *name, char *dir, size_t n)
{
    snprintf(dir, n, "%s/%s", tmpdir, name);
    mkdir(dir, 0777);
    char path[512];
    snprintf(path, sizeof path, "%s/%s.db", tmpdir, name);
    unlink(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    return db;
}

static void file_in(char *buf, size_t n, const char *dir, const char *name) { snprintf(buf, n, "%s/%s", dir, name); }

static void import_dir(sqlite3 *db, const char *dir)
{
    char *paths[] = {(char *)dir};
    ingest_options o = {.msg = quiet(), .jobs = 2};
    ingest_stats st;
    pl_err err;
    pl_clear(&err);
    int rc = ingest_c3d(db, paths, 1, &o, &st, &err);
    if (rc != PL_OK)
        fail_msg("import: %s", err.msg);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static int compute(sqlite3 *db, int force, compute_kin_stats *st)
{
    compute_kin_options o = {.force = force, .jobs = 2, .msg = quiet()};
    pl_err err;
    pl_clear(&err);
    return compute_kin(db, &o, st, &err);
}

static long long q_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    if (sqlite3_step(st) != SQLITE_ROW)
        fail_msg("%s: no row", sql);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

static double q_double(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    if (sqlite3_step(st) != SQLITE_ROW)
        fail_msg("%s: no row", sql);
    double v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

static char *q_text(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    if (sqlite3_step(st) != SQLITE_ROW)
        fail_msg("%s: no row", sql);
    const char *t = (const char *)sqlite3_column_text(st, 0);
    char *r = strdup(t ? t : "(null)");
    sqlite3_finalize(st);
    return r;
}

static long long trial_id(sqlite3 *db, const char *file_part)
{
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT id FROM trial WHERE path LIKE '%%%s'", file_part);
    return q_int(db, sql);
}

/* The stored q (or qd) BLOB of a trial: frames x 13 doubles, read independently of the stage
 * (little-endian float64 as 003_kinematics.sql documents). */
static double *stored(sqlite3 *db, long long id, const char *col, size_t *n)
{
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT %s, frames FROM trial_kinematics WHERE trial_id = %lld", col, id);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    size_t frames = (size_t)sqlite3_column_int64(st, 1);
    const unsigned char *b = sqlite3_column_blob(st, 0);
    assert_non_null(b);
    size_t bytes = (size_t)sqlite3_column_bytes(st, 0);
    assert_int_equal(blob_count(b, bytes, 8), frames * 13);
    double *v = malloc(frames * 13 * sizeof *v);
    assert_non_null(v);
    assert_int_equal(blob_decode(b, bytes, frames * 13, v), BLOB_OK);
    sqlite3_finalize(st);
    *n = frames;
    return v;
}

/* The stored series are on a grid of at most 2^-16 of each column's largest magnitude
 * (src/base/blob.h): the rounding bound of column c of v (n frames x 13), which a comparison
 * of a stored value with an analytic one adds to the kinematics' own error. */
static double grid13(const double *v, size_t n, size_t c)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i * 13 + c]))
            m = fmax(m, fabs(v[i * 13 + c]));
    return 7.63e-6 * m;
}

static void set_param(sqlite3 *db, const char *name, double v)
{
    char sql[200];
    snprintf(sql, sizeof sql, "UPDATE model_param SET value = %.17g WHERE name = '%s'", v, name);
    assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_changes(db), 1);
}

/* The frame of the analytic GH axial extremum over [a, b] (min when sign < 0). */
static size_t analytic_extremum(int kind, size_t a, size_t b, int sign)
{
    size_t best = a;
    for (size_t i = a; i <= b; i++)
        if (sign * angle(kind, 5, (double)i / RATE) > sign * angle(kind, 5, (double)best / RATE))
            best = i;
    return best;
}

/* ---- tests ---------------------------------------------------------------------------------- */

/* The test's own motion has what the issue asks of it. */
static void test_motion_is_pitch_like(void **state)
{
    (void)state;
    double min_ax = 1e9, max_vel = 0;
    for (double t = 0; t < 0.8; t += 1e-4) {
        double ax = angle(0, 5, t);
        double v = (angle(0, 5, t + 1e-6) - angle(0, 5, t - 1e-6)) / 2e-6;
        min_ax = fmin(min_ax, ax);
        max_vel = fmax(max_vel, v);
    }
    assert_true(min_ax < -180 * DEG);  /* past -180 deg: the stage must unwrap */
    assert_true(max_vel > 6000 * DEG);
}

/* No noise, no filter: angles within 1e-6 rad of the analytic functions.  The markers travel
 * as float32 millimetres and then float32 metres (|coordinate| < 1 m: each rounding at most
 * 3e-8 m); on the 10-12 cm marker baselines of this test (wider than a real wrist, 2 STY = 12 cm:
 * the worst case of two roundings, 2 sqrt(3) 6e-8 m / baseline per axis, would reach 3e-6 rad
 * on a 6 cm wrist) that stays below 1e-6 rad.
 * Velocities: central differences of angles within 1e-6 rad differ from the central
 * differences of the analytic angles by at most 2 x 1e-6 / (2 h) = 2.5e-4 rad/s. */
static void test_pitch_exact(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("exact", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "p1_pitch.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 1);
    assert_int_equal(st.failed, 0);
    long long id = trial_id(db, "p1_pitch.c3d");
    size_t n;
    double *q = stored(db, id, "q", &n);
    double *qd = stored(db, id, "qd", &n);
    assert_int_equal(n, NF);
    double h = 1.0 / RATE;
    for (size_t i = 0; i < n; i++) {
        double t = (double)i * h, o[3];
        trunk_origin(0, t, o);
        for (int c = 0; c < 3; c++)
            KT_NEAR(q[i * 13 + (size_t)c], o[c], 1e-6 + grid13(q, n, (size_t)c));
        for (int k = 0; k < 10; k++) {
            if (getenv("KIN_DEBUG") && fabs(q[i * 13 + 3 + (size_t)k] - angle(0, k, t)) > 3e-7)
                fprintf(stderr, "frame %zu angle %d err %.3g\n", i, k, q[i * 13 + 3 + (size_t)k] - angle(0, k, t));
        }
        for (int k = 0; k < 10; k++)
            KT_NEAR(q[i * 13 + 3 + (size_t)k], angle(0, k, t), 1e-6 + grid13(q, n, 3 + (size_t)k));
        if (i == 0 || i + 1 == n)
            continue;
        for (int k = 0; k < 10; k++) {
            double cd = (angle(0, k, t + h) - angle(0, k, t - h)) / (2 * h);
            KT_NEAR(qd[i * 13 + 3 + (size_t)k], cd, 2.5e-4 + grid13(qd, n, 3 + (size_t)k));
        }
    }
    /* Events at the analytic frames. */
    size_t mer = analytic_extremum(0, FC_FRAME, BR_FRAME, -1);
    size_t mir = analytic_extremum(0, BR_FRAME + 1, BR_FRAME + 25, +1);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'FC'"), FC_FRAME);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'MER'"), (long long)mer);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'BR'"), BR_FRAME);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'MIR'"), (long long)mir);
    char *m = q_text(db, "SELECT group_concat(method, ',') FROM (SELECT method FROM trial_event ORDER BY frame, event)");
    assert_string_equal(m, "force_plate,angle_extremum,ball_markers,angle_extremum");
    free(m);
    KT_NEAR(q_double(db, "SELECT time_s FROM trial_event WHERE event = 'BR'"), BR_FRAME / RATE, 1e-12);
    double span = (double)(mir - FC_FRAME);
    KT_NEAR(q_double(db, "SELECT pct FROM trial_event WHERE event = 'MER'"), 100.0 * (double)(mer - FC_FRAME) / span, 1e-9);
    KT_NEAR(q_double(db, "SELECT pct FROM trial_event WHERE event = 'BR'"), 100.0 * (BR_FRAME - FC_FRAME) / span, 1e-9);
    /* The pitch cycle: 101 points; the value at point j is the angle at frame FC + j/100 (MIR -
     * FC), by cubic spline through the full-rate samples, whose error is at most
     * (5/384) h^4 max|q''''|; the fastest function, the 0.02 s internal-rotation bump of height
     * 2.618 rad, has |q''''| <= 12 x 2.618 / 0.02^4 = 2.0e8 rad/s^4, so 6.5e-4 rad; 1e-3 is used. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle"), 101);
    sqlite3_stmt *cs;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT point, pct, trunk_tilt, trunk_lean, trunk_rotation, gh_abduction, "
                                            "gh_horizontal_abduction, gh_rotation, elbow_flexion, wrist_flexion, "
                                            "wrist_ulnar_deviation, wrist_pronation FROM cycle ORDER BY point",
                                        -1, &cs, NULL), SQLITE_OK);
    while (sqlite3_step(cs) == SQLITE_ROW) {
        int j = sqlite3_column_int(cs, 0);
        KT_NEAR(sqlite3_column_double(cs, 1), (double)j, 1e-12);
        double t = (FC_FRAME + j / 100.0 * span) * h;
        for (int k = 0; k < 10; k++)
            KT_NEAR(sqlite3_column_double(cs, 2 + k), angle(0, k, t), j == 0 || j == 100 ? 1e-6 + 2 * grid13(q, n, 3 + (size_t)k) : 1e-3);
    }
    sqlite3_finalize(cs);
    /* Velocities in the cycle and at the events are the full-rate ones at whole frames; the
     * full-rate series is stored on its grid (blob.h), so it matches to the grid's rounding
     * (the cycle's on its own grid, at most as coarse), not to the double the event row keeps. */
    KT_NEAR(q_double(db, "SELECT gh_rotation_vel FROM cycle WHERE point = 0"), qd[FC_FRAME * 13 + 8],
            1e-9 + 2 * grid13(qd, n, 8));
    KT_NEAR(q_double(db, "SELECT elbow_flexion_vel FROM cycle WHERE point = 100"), qd[mir * 13 + 9],
            1e-9 + 2 * grid13(qd, n, 9));
    KT_NEAR(q_double(db, "SELECT wrist_pronation_vel FROM trial_event WHERE event = 'BR'"), qd[BR_FRAME * 13 + 12],
            1e-9 + grid13(qd, n, 12));
    KT_NEAR(q_double(db, "SELECT trunk_rotation FROM trial_event WHERE event = 'MER'"), q[mer * 13 + 5], grid13(q, n, 5));
    /* trial_summary: exact full-rate values at the events, in degrees. */
    KT_NEAR(q_double(db, "SELECT max_external_rotation_deg FROM trial_summary"), -angle(0, 5, (double)mer * h) / DEG, 1e-4);
    KT_NEAR(q_double(db, "SELECT trunk_lean_br_deg FROM trial_summary"), angle(0, 1, BR_FRAME * h) / DEG, 1e-4);
    KT_NEAR(q_double(db, "SELECT elbow_flexion_fc_deg FROM trial_summary"), angle(0, 6, FC_FRAME * h) / DEG, 1e-4);
    double peak = 0;
    for (size_t i = FC_FRAME; i <= mir; i++)
        peak = fmax(peak, (angle(0, 5, (double)(i + 1) * h) - angle(0, 5, (double)(i - 1) * h)) / (2 * h));
    KT_NEAR(q_double(db, "SELECT max_ir_velocity_dps FROM trial_summary"), peak / DEG, 0.05);
    assert_true(q_double(db, "SELECT max_ir_velocity_dps FROM trial_summary") > 6000);
    /* Segment lengths from markers: L4, L5, L7 as placed. */
    KT_NEAR(q_double(db, "SELECT L4_m FROM trial_kinematics"), L4, 1e-6);
    KT_NEAR(q_double(db, "SELECT L5_m FROM trial_kinematics"), L5, 1e-6);
    KT_NEAR(q_double(db, "SELECT L7_m FROM trial_kinematics"), 2 * FIN, 1e-6);
    KT_NEAR(q_double(db, "SELECT L3_m FROM trial_kinematics"), EPI, 1e-6);
    char *g = q_text(db, "SELECT ghjc_method FROM trial_kinematics");
    assert_string_equal(g, "offset");
    free(g);
    assert_int_equal(q_int(db, "SELECT pitchlab_series(omega) FROM trial_kinematics"), NF * 12);
    /* The stored GHJC path is the offset rule's point placed by markers_at. */
    sqlite3_stmt *gs;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT ghjc FROM trial_kinematics", -1, &gs, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(gs), SQLITE_ROW);
    double gb[NF * 3];
    assert_int_equal(blob_decode(sqlite3_column_blob(gs, 0), (size_t)sqlite3_column_bytes(gs, 0), NF * 3, gb), BLOB_OK);
    double gmax[3] = {0, 0, 0}; /* the stored grid: 2^-17 of each column's largest magnitude */
    for (size_t i = 0; i < NF; i++)
        for (size_t c = 0; c < 3; c++)
            gmax[c] = fmax(gmax[c], fabs(gb[3 * i + c]));
    for (size_t i = 0; i < NF; i += 7) {
        double p[NMK][3], gh[3];
        markers_at(0, i, 0, p, gh);
        for (size_t c = 0; c < 3; c++) {
            double v = gb[3 * i + c];
            KT_NEAR(v, gh[c], 1e-6 + 7.63e-6 * gmax[c]);
        }
    }
    sqlite3_finalize(gs);

    /* Export: the kinematics columns and the stored values in degrees. */
    char csv[400];
    file_in(csv, sizeof csv, dir, "export.csv");
    FILE *out = fopen(csv, "w");
    pl_err err;
    assert_int_equal(compute_kin_export_csv(db, id, out, &err), PL_OK);
    fclose(out);
    FILE *in = fopen(csv, "r");
    char line[4096];
    assert_non_null(fgets(line, sizeof line, in));
    assert_string_equal(line, "frame,time_s,trunk_x_m,trunk_y_m,trunk_z_m,trunk_tilt_deg,trunk_tilt_vel_dps,"
                              "trunk_lean_deg,trunk_lean_vel_dps,trunk_rotation_deg,trunk_rotation_vel_dps,"
                              "gh_abduction_deg,gh_abduction_vel_dps,gh_horizontal_abduction_deg,"
                              "gh_horizontal_abduction_vel_dps,gh_rotation_deg,gh_rotation_vel_dps,elbow_flexion_deg,"
                              "elbow_flexion_vel_dps,wrist_flexion_deg,wrist_flexion_vel_dps,wrist_ulnar_deviation_deg,"
                              "wrist_ulnar_deviation_vel_dps,wrist_pronation_deg,wrist_pronation_vel_dps\n");
    size_t rows = 0;
    while (fgets(line, sizeof line, in)) {
        double v[25];
        char *p = line;
        for (int c = 0; c < 25; c++) {
            v[c] = strtod(p, &p);
            p++;
        }
        assert_int_equal((size_t)v[0], rows);
        KT_NEAR(v[1], (double)rows / RATE, 1e-9);
        KT_NEAR(v[15], angle(0, 5, (double)rows / RATE) / DEG, 1e-4 + grid13(q, n, 8) / DEG);
        KT_NEAR(v[16], qd[rows * 13 + 8] / DEG, 1e-5 * fabs(v[16]) + 1e-6);
        rows++;
    }
    fclose(in);
    assert_int_equal(rows, NF);
    /* Export errors: an unknown trial. */
    out = fopen(csv, "w");
    assert_int_equal(compute_kin_export_csv(db, 999, out, &err), PL_ENOTFOUND);
    fclose(out);
    free(q);
    free(qd);
    db_close(db);
}

/* 1 mm Gaussian noise on every coordinate, filter at 15 Hz, the slow motion (every angle below
 * 3 Hz, where the zero-lag filter's gain 1 / (1 + (f / fc)^8) differs from 1 by < 3e-6 and its
 * phase is zero, so the filter leaves the signal itself unchanged).  Bounds: the filter passes
 * white noise of sigma 1 mm as noise of sigma ~ 1 mm x sqrt(B / (fs / 2)) with B ~ 16 Hz the
 * noise bandwidth of the 4th-order zero-lag response at fc = 15 Hz, i.e. ~0.36 mm; an axis
 * through two markers d apart tilts by ~ sqrt(2) 0.36 mm / d, 8.5e-3 rad for the 6 cm
 * styloids, and a Cardan angle collects up to about two such axes: RMS <= 0.015 rad, and,
 * over 180 frames, no error above 4 RMS = 0.06 rad.  Velocities: differentiating noise of
 * bandwidth B multiplies its RMS by about 2 pi B / sqrt(3) ~ 58 /s: RMS <= 1 rad/s.  The ten
 * frames at each end are left out (the reflection padding's start-up). */
static void test_noise_filtered(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("noise", dir, sizeof dir);
    synth s = synth_default();
    s.kind = 1;
    s.noise_m = 0.001;
    file_in(f, sizeof f, dir, "noisy.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 1);
    size_t n;
    double *q = stored(db, trial_id(db, "noisy.c3d"), "q", &n);
    double *qd = stored(db, trial_id(db, "noisy.c3d"), "qd", &n);
    double h = 1.0 / RATE;
    for (int k = 0; k < 10; k++) {
        double ss = 0, sv = 0, worst = 0;
        size_t cnt = 0;
        for (size_t i = 10; i + 10 < n; i++) {
            double t = (double)i * h;
            double e = q[i * 13 + 3 + (size_t)k] - angle(1, k, t);
            double ev = qd[i * 13 + 3 + (size_t)k] - (angle(1, k, t + 1e-6) - angle(1, k, t - 1e-6)) / 2e-6;
            ss += e * e;
            sv += ev * ev;
            worst = fmax(worst, fabs(e));
            cnt++;
        }
        double rms = sqrt(ss / (double)cnt), rmsv = sqrt(sv / (double)cnt);
        if (!(rms <= 0.015 && worst <= 0.06 && rmsv <= 1.0))
            fail_msg("angle %d: rms %.4g rad, worst %.4g rad, velocity rms %.4g rad/s", k, rms, worst, rmsv);
    }
    free(q);
    free(qd);
    db_close(db);
}

static void write_subjects_and_trials(const char *dir, const char *subjects, const char *trials)
{
    char p[400];
    file_in(p, sizeof p, dir, "subjects.csv");
    write_text(p, subjects);
    file_in(p, sizeof p, dir, "trials.csv");
    write_text(p, trials);
}

static void import_csvs(sqlite3 *db, const char *dir)
{
    char p[400];
    size_t n;
    pl_err err;
    file_in(p, sizeof p, dir, "subjects.csv");
    if (ingest_subjects_csv(db, p, &n, &err))
        fail_msg("%s", err.msg);
    file_in(p, sizeof p, dir, "trials.csv");
    if (ingest_trials_csv(db, p, &n, &err))
        fail_msg("%s", err.msg);
}

/* A left-handed pitcher's trial is the right-hander's reflected in the lab's X-Z plane with
 * L/R labels swapped; mirrored by the stage, it gives the right-hander's angles (negating a
 * float is exact, so they agree to rounding of the computation). */
static void test_left_handed_mirror(void **state)
{
    (void)state;
    char dir[300], f[400], buf[2000];
    sqlite3 *db = fresh("mirror", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "right.c3d");
    write_trial(f, &s);
    s.left = 1;
    file_in(f, sizeof f, dir, "left.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf, "file,pitcher,session_date,pitch_type\n%s/right.c3d,PR,2026-01-02,FF\n%s/left.c3d,PL,2026-01-02,FF\n", dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPR,R,1.85,88\nPL,L,1.90,92\n", buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 2);
    size_t n;
    double *qr = stored(db, trial_id(db, "right.c3d"), "q", &n);
    double *ql = stored(db, trial_id(db, "left.c3d"), "q", &n);
    for (size_t k = 0; k < n * 13; k++)
        KT_NEAR(ql[k], qr[k], 1e-9);
    assert_int_equal(q_int(db, "SELECT mirrored FROM trial_kinematics WHERE trial_id = (SELECT id FROM trial WHERE path LIKE '%left.c3d')"), 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_event WHERE event IN ('FC', 'MER', 'BR', 'MIR')"), 8);
    /* The plate carries 812.5 N: 10 % of either body weight, not 100 %. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_event WHERE event = 'FP10' AND method = 'force_plate_10pct_bw'"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_event WHERE event IN ('FP100', 'PKH')"), 0);
    /* The modelling view carries the real hand. */
    char *h = q_text(db, "SELECT group_concat(throws, '') FROM (SELECT throws FROM pitch_summary ORDER BY pitcher)");
    assert_string_equal(h, "LR");
    free(h);
    KT_NEAR(q_double(db, "SELECT mass_kg FROM pitch_summary WHERE pitcher = 'PL'"), 92, 1e-12);
    free(qr);
    free(ql);
    db_close(db);
}

/* Blobs and event rows of two trials must be identical, byte for byte. */
static void assert_same_results(sqlite3 *db, const char *a, const char *b)
{
    char sql[600];
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM trial_kinematics x, trial_kinematics y WHERE x.trial_id = (SELECT id FROM trial WHERE "
             "path LIKE '%%%s') AND y.trial_id = (SELECT id FROM trial WHERE path LIKE '%%%s') AND x.q = y.q AND "
             "x.qd = y.qd AND x.qdd = y.qdd AND x.omega = y.omega AND x.ghjc = y.ghjc AND x.L4_m = y.L4_m",
             a, b);
    assert_int_equal(q_int(db, sql), 1);
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM trial_event x JOIN trial_event y USING (event, frame, method) WHERE x.trial_id = "
             "(SELECT id FROM trial WHERE path LIKE '%%%s') AND y.trial_id = (SELECT id FROM trial WHERE path LIKE '%%%s')",
             a, b);
    long long same = q_int(db, sql);
    snprintf(sql, sizeof sql, "SELECT count(*) FROM trial_event WHERE trial_id = (SELECT id FROM trial WHERE path LIKE '%%%s')",
             a);
    assert_true(same >= 4);
    assert_int_equal(q_int(db, sql), same);
}

/* Lab marker sets with no marker map: the same motion labelled with Appendix B names (shoulder
 * cluster left out) and with Driveline OpenBiomechanics / Plug-in Gait names (Subject:
 * prefixes, lower case, RSHO, RMELB, RUPA, RFRM) gives identical results, for either throwing
 * arm; without the cluster the GHJC is the MODEL.md 2 offset, which the trial records, and the
 * angles are the analytic ones (markers_at places the offset's GHJC).  The trial-mean RSAC
 * and CLAV in the trunk frame are the ones written; RSAA, absent, sits at the pose_rsaa offset
 * from the trial-mean GHJC, so both dynamics models compute (the infraspinatus has its
 * origin) and give identical moments, loads and muscle lengths for both labellings.  A trial
 * lacking what a frame needs fails naming the markers and the frame. */
static void test_lab_marker_sets(void **state)
{
    (void)state;
    char dir[300], f[400], buf[2000];
    sqlite3 *db = fresh("obp", dir, sizeof dir);
    synth s = synth_default();
    s.no_cluster = 1;
    file_in(f, sizeof f, dir, "r_appb.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.obp = 1;
    file_in(f, sizeof f, dir, "r_obp.c3d");
    write_trial(f, &s);
    s.left = 1;
    file_in(f, sizeof f, dir, "l_obp.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.left = 1;
    s.no_cluster = 1;
    file_in(f, sizeof f, dir, "l_appb.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.obp = 1;
    s.omit = K_RWRB;
    file_in(f, sizeof f, dir, "r_obp_nowrb.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf,
             "file,pitcher,session_date,pitch_type\n%s/r_appb.c3d,PA,2026-03-01,FF\n%s/r_obp.c3d,PB,2026-03-01,FF\n"
             "%s/l_obp.c3d,PC,2026-03-01,FF\n%s/l_appb.c3d,PD,2026-03-01,FF\n%s/r_obp_nowrb.c3d,PB,2026-03-01,FF\n",
             dir, dir, dir, dir, dir);
    write_subjects_and_trials(dir,
                              "pitcher,throws,height_m,mass_kg\nPA,R,1.85,88\nPB,R,1.85,88\nPC,L,1.85,88\nPD,L,1.85,88\n",
                              buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_EPARTIAL);
    assert_int_equal(st.computed, 4);
    assert_int_equal(st.failed, 1);
    assert_same_results(db, "r_appb.c3d", "r_obp.c3d");
    assert_same_results(db, "l_appb.c3d", "l_obp.c3d");
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics WHERE status = 'ok' AND ghjc_method = 'offset' "
                               "AND ghjc_note LIKE 'no shoulder cluster (RSAA, RSPC absent)%'"), 4);
    size_t n;
    double *q = stored(db, trial_id(db, "r_obp.c3d"), "q", &n);
    double *ql = stored(db, trial_id(db, "l_obp.c3d"), "q", &n);
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 10; k++) {
            KT_NEAR(q[i * 13 + 3 + (size_t)k], angle(0, k, (double)i / RATE), 1e-6 + grid13(q, n, 3 + (size_t)k));
            KT_NEAR(ql[i * 13 + 3 + (size_t)k], q[i * 13 + 3 + (size_t)k], 1e-9 + 2 * grid13(q, n, 3 + (size_t)k));
        }
    free(q);
    free(ql);
    char *r = q_text(db, "SELECT reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id "
                         "WHERE t.path LIKE '%r_obp_nowrb.c3d'");
    assert_string_equal(r, "missing marker(s) RWRB (built-in marker names): no wrist centre WJC and forearm frame F "
                           "(from RWRA RWRB), no hand frame W (from RWRA RWRB RFIN)");
    free(r);

    /* The landmarks: RSAC and CLAV as written (float32 millimetres: 1e-6 m), RSAA from the GHJC
     * and pose_rsaa_* (0.03, 0, 0.035 m in T). */
    static const char *const xyz = "xyz";
    const double rsaa_off[3] = {0.03, 0.0, 0.035};
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics WHERE status = 'ok' AND landmark_note LIKE "
                               "'markers; no RSAA%'"), 4);
    for (int c = 0; c < 3; c++) {
        char sql[300];
        snprintf(sql, sizeof sql, "SELECT max(abs(rsac_trunk_%c_m - %.17g)) FROM trial_kinematics WHERE status = 'ok'",
                 xyz[c], RSAC_T[c]);
        KT_NEAR(q_double(db, sql), 0.0, 1e-6);
        snprintf(sql, sizeof sql, "SELECT max(abs(clav_trunk_%c_m - %.17g)) FROM trial_kinematics WHERE status = 'ok'",
                 xyz[c], CLAV_T[c]);
        KT_NEAR(q_double(db, sql), 0.0, 1e-6);
        snprintf(sql, sizeof sql, "SELECT max(abs(rsaa_trunk_%c_m - ghjc_trunk_%c_m - %.17g)) FROM trial_kinematics "
                 "WHERE status = 'ok'", xyz[c], xyz[c], rsaa_off[c]);
        KT_NEAR(q_double(db, sql), 0.0, 1e-15);
    }
    /* Both dynamics models. */
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .jobs = 1};
    compute_dyn_stats ds;
    pl_err err;
    int drc = compute_dyn_run(db, &dopt, &ds, &err);
    if (drc)
        print_error("dynamics: %s\n", err.msg);
    assert_int_equal(drc, PL_OK);
    assert_int_equal(ds.computed, 8);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_dynamics WHERE status = 'ok' AND muscle_length IS NOT NULL "
                               "AND ghjc_source = 'kinematics'"), 8);
    static const char *const pairs[2][2] = {{"r_appb.c3d", "r_obp.c3d"}, {"l_appb.c3d", "l_obp.c3d"}};
    for (int k = 0; k < 2; k++) {
        char sql[800];
        snprintf(sql, sizeof sql,
                 "SELECT count(*) FROM trial_dynamics x JOIN trial_dynamics y USING (model) WHERE x.trial_id = "
                 "(SELECT id FROM trial WHERE path LIKE '%%%s') AND y.trial_id = (SELECT id FROM trial WHERE path LIKE "
                 "'%%%s') AND x.net = y.net AND x.drive = y.drive AND x.muscle_q = y.muscle_q AND x.muscle_length = "
                 "y.muscle_length AND x.loads = y.loads AND x.ghjc_x_m = y.ghjc_x_m",
                 pairs[k][0], pairs[k][1]);
        assert_int_equal(q_int(db, sql), 2);
    }
    db_close(db);
}

/* The lower body through import, compute and the poi_lower_body view: OBP's foot events at
 * the frames the closed-form lead-plate force reaches 10 % and 100 % of body weight, peak knee
 * height at the Gaussian's peak, and the view's columns against the geometry of lower_at and
 * the plate forces (the 40 Hz filter leaves smooth ramps and plateaus within 0.5 %). */
#define R_ID "(SELECT id FROM trial WHERE path LIKE '%/low.c3d')"
#define L_ID "(SELECT id FROM trial WHERE path LIKE '%/l_low.c3d')"
static double fit_view_col(sqlite3 *db, const char *col)
{
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT %s FROM poi_lower_body b JOIN trial t ON t.id = b.trial_id WHERE t.path LIKE '%%low.c3d' "
             "AND t.path NOT LIKE '%%l_low.c3d'", col);
    return q_double(db, sql);
}

static void test_lower_body(void **state)
{
    (void)state;
    char dir[300], f[400], buf[1000];
    sqlite3 *db = fresh("lower", dir, sizeof dir);
    synth s = synth_default();
    s.lower = 1;
    file_in(f, sizeof f, dir, "low.c3d");
    write_trial(f, &s);
    s.left = 1;
    file_in(f, sizeof f, dir, "l_low.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf, "file,pitcher,session_date,pitch_type\n%s/low.c3d,PL,2026-03-02,FF\n%s/l_low.c3d,PM,2026-03-02,FF\n", dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPL,R,1.85,88\nPM,L,1.85,88\n", buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 2);
    const double bw = 88 * 9.81;
    size_t k10 = 0, k100 = 0;
    while (LEAD_FZ * lead_weight(k10) < 0.10 * bw)
        k10++;
    while (LEAD_FZ * lead_weight(k100) < bw)
        k100++;
    size_t f10 = k10 / APF, f100 = k100 / APF;
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'FP10' AND method = 'force_plate_10pct_bw' "
                           "AND trial_id = " R_ID),
                     (long long)f10);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'FP100' AND method = 'force_plate_100pct_bw' "
                           "AND trial_id = " R_ID),
                     (long long)f100);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'PKH' AND method = 'knee_marker_height' "
                           "AND trial_id = " R_ID), 25);
    long long fc = q_int(db, "SELECT frame FROM trial_event WHERE event = 'FC' AND trial_id = " R_ID);
    long long mir = q_int(db, "SELECT frame FROM trial_event WHERE event = 'MIR' AND trial_id = " R_ID);
    long long br = q_int(db, "SELECT frame FROM trial_event WHERE event = 'BR' AND trial_id = " R_ID);
    KT_NEAR(q_double(db, "SELECT pct FROM trial_event WHERE event = 'PKH' AND trial_id = " R_ID),
            100.0 * (25.0 - (double)fc) / (double)(mir - fc), 1e-9);
    /* The view. */
    char *e = q_text(db, "SELECT fp_event FROM poi_lower_body WHERE trial_id = " R_ID);
    assert_string_equal(e, "FP100");
    free(e);
    double t = (double)f100 / RATE, low[NLOW][3];
    lower_at(f100, low);
    double dx = low[L_LANK][0] - low[L_RANK][0], dy = low[L_LANK][1] - low[L_RANK][1];
    const double deg = 180.0 / PI;
    KT_NEAR(fit_view_col(db, "stride_length"), 100.0 * dx / 1.85, 1e-4);
    KT_NEAR(fit_view_col(db, "stride_angle"), atan2(-dy, dx) * deg, 1e-4);
    KT_NEAR(fit_view_col(db, "pelvis_anterior_tilt_fp"), PEL_TILT * deg, 1e-4);
    KT_NEAR(fit_view_col(db, "pelvis_lateral_tilt_fp"), PEL_LEAN * deg, 1e-4);
    KT_NEAR(fit_view_col(db, "pelvis_rotation_fp"), pelvis_rotation(t) * deg, 1e-4);
    KT_NEAR(fit_view_col(db, "rotation_hip_shoulder_separation_fp"), (pelvis_rotation(t) - angle(0, 2, t)) * deg, 1e-4);
    double best = -INFINITY;
    for (long long i = fc; i <= br; i++) {
        double ti = (double)i / RATE;
        best = fmax(best, pelvis_rotation(ti) - angle(0, 2, ti));
    }
    KT_NEAR(fit_view_col(db, "max_rotation_hip_shoulder_separation"), best * deg, 1e-4);
    KT_NEAR(fit_view_col(db, "lead_grf_z_max"), LEAD_FZ, 0.005 * LEAD_FZ);
    KT_NEAR(fit_view_col(db, "lead_grf_x_max"), 300, 1.5);
    KT_NEAR(fit_view_col(db, "lead_grf_y_max"), 80, 0.4);
    double lead_mag = sqrt(1500.0 * 1500.0 + 300.0 * 300.0 + 80.0 * 80.0);
    KT_NEAR(fit_view_col(db, "lead_grf_mag_max"), lead_mag, 0.005 * lead_mag);
    KT_NEAR(fit_view_col(db, "rear_grf_z_max"), 650, 3.25);
    KT_NEAR(fit_view_col(db, "rear_grf_x_max"), 120, 0.6);
    KT_NEAR(fit_view_col(db, "rear_grf_mag_max"), sqrt(650.0 * 650.0 + 120.0 * 120.0), 3.5);
    /* smootherstep's steepest slope is 15/8 per ramp length (60 samples at 1000 Hz). */
    double rfd = lead_mag * 1.875 * RATE * APF / LEAD_RAMP;
    KT_NEAR(fit_view_col(db, "peak_rfd_lead"), rfd, 0.03 * rfd);
    assert_true(fabs(fit_view_col(db, "peak_rfd_rear")) < 0.01 * rfd);
    KT_NEAR(fit_view_col(db, "lead_grf_angle_at_max"), atan2(1500.0, 300.0) * deg, 0.05);
    KT_NEAR(fit_view_col(db, "rear_grf_angle_at_max"), atan2(650.0, 120.0) * deg, 0.05);
    /* Pelvis rotation velocity: the logistic's derivative 1.7 L (1 - L) / 0.05 peaks at
     * t = 0.36 s (frame 90), the trunk's 1.8 L (1 - L) / 0.05 at 0.42 s (frame 105). */
    double vmax = 0;
    for (long long i = 0; i <= mir; i++) {
        double L = logistic((double)i / RATE, 0.36, 0.05);
        vmax = fmax(vmax, 1.7 * L * (1 - L) / 0.05);
    }
    KT_NEAR(fit_view_col(db, "max_pelvis_rotational_velo"), vmax * deg, 0.5);
    KT_NEAR(fit_view_col(db, "timing_peak_torso_to_peak_pelvis_rot_velo"), 15.0 / RATE, 1e-12);
    /* The left-hander's mirrored scene reads as the right-hander's: the same events and the
     * same columns (the lateral force mirrored back with the markers). */
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_event a JOIN trial_event b ON b.event = a.event AND "
                               "b.frame = a.frame AND b.method = a.method WHERE a.trial_id = " R_ID " AND b.trial_id = " L_ID),
                     q_int(db, "SELECT count(*) FROM trial_event WHERE trial_id = " R_ID));
    static const char *const cols[] = {"stride_length", "stride_angle", "pelvis_anterior_tilt_fp", "pelvis_lateral_tilt_fp",
                                       "pelvis_rotation_fp", "rotation_hip_shoulder_separation_fp",
                                       "max_rotation_hip_shoulder_separation", "rear_grf_x_max", "rear_grf_y_max",
                                       "rear_grf_z_max", "rear_grf_mag_max", "lead_grf_x_max", "lead_grf_y_max",
                                       "lead_grf_z_max", "lead_grf_mag_max", "peak_rfd_rear", "peak_rfd_lead",
                                       "lead_grf_angle_at_max", "rear_grf_angle_at_max", "max_pelvis_rotational_velo",
                                       "timing_peak_torso_to_peak_pelvis_rot_velo"};
    for (size_t c = 0; c < sizeof cols / sizeof cols[0]; c++) {
        char sql[300];
        snprintf(sql, sizeof sql, "SELECT abs(a.%s - b.%s) FROM poi_lower_body a, poi_lower_body b WHERE a.trial_id = %s "
                                  "AND b.trial_id = %s", cols[c], cols[c], R_ID, L_ID);
        KT_NEAR(q_double(db, sql), 0.0, 1e-6);
    }
    db_close(db);
}

/* A 5-frame gap is filled (counted, the frames computed); a 40-frame gap is left: every output
 * of its frames is NULL (NaN in the BLOB, empty in the export) and it is counted. */
static void test_gaps(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("gaps", dir, sizeof dir);
    synth s = synth_default();
    s.gap5 = s.gap40 = 1;
    file_in(f, sizeof f, dir, "gappy.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(q_int(db, "SELECT gaps_filled FROM trial_kinematics"), 1);
    assert_int_equal(q_int(db, "SELECT frames_filled FROM trial_kinematics"), 5);
    assert_int_equal(q_int(db, "SELECT gaps_left FROM trial_kinematics"), 1);
    assert_int_equal(q_int(db, "SELECT frames_left FROM trial_kinematics"), 40);
    assert_int_equal(q_int(db, "SELECT frames_invalid FROM trial_kinematics"), 40);
    size_t n;
    long long id = trial_id(db, "gappy.c3d");
    double *q = stored(db, id, "q", &n);
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / RATE;
        int left = i >= 150 && i < 190;
        for (int k = 0; k < 10; k++) {
            double v = q[i * 13 + 3 + (size_t)k];
            if (left) {
                assert_true(isnan(v));
            } else {
                /* In the filled frames the wrist marker is a cubic spline through 4 + 4
                 * samples of a motion below 1 Hz: error O(h^4 x'''') ~ 1e-9 m, far below the
                 * 1e-6 rad of the float32 markers (plus the stored grid). */
                KT_NEAR(v, angle(0, k, t), (i >= 40 && i < 45 ? 5e-4 : 1e-6) + grid13(q, n, 3 + (size_t)k));
            }
        }
    }
    free(q);
    /* Export: empty cells in the long gap. */
    char csv[400], line[4096];
    file_in(csv, sizeof csv, dir, "gappy.csv");
    FILE *out = fopen(csv, "w");
    pl_err err;
    assert_int_equal(compute_kin_export_csv(db, id, out, &err), PL_OK);
    fclose(out);
    FILE *in = fopen(csv, "r");
    for (int r = 0; r <= 160; r++)
        assert_non_null(fgets(line, sizeof line, in));
    fclose(in);
    assert_string_equal(line, "159,0.636,,,,,,,,,,,,,,,,,,,,,,,\n");
    db_close(db);
}

/* One batch with bad trials and good ones: each bad trial is stored as failed with its reason
 * and nothing else, the trial without foot contact keeps its kinematics but gets no events
 * and no cycle, and the good trials compute. */
static void test_bad_input_batch(void **state)
{
    (void)state;
    char dir[300], f[400], buf[3000];
    sqlite3 *db = fresh("bad", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "a_good.c3d");
    write_trial(f, &s);
    s.omit = K_RELB;
    file_in(f, sizeof f, dir, "b_no_relb.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.plate = 0;
    file_in(f, sizeof f, dir, "c_no_fc.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.jump_frame = 90;
    file_in(f, sizeof f, dir, "d_jump.c3d");
    write_trial(f, &s);
    /* Lab labels M01.. with a marker map: the map's own session computes, a session whose
     * trial carries Appendix B labels under the same map does not (the wrong map). */
    s = synth_default();
    s.lab_names = 1;
    file_in(f, sizeof f, dir, "e_labmap.c3d");
    write_trial(f, &s);
    s = synth_default();
    file_in(f, sizeof f, dir, "f_wrongmap.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf,
             "file,pitcher,session_date,pitch_type\n%s/e_labmap.c3d,PM,2026-02-01,FF\n%s/f_wrongmap.c3d,PW,2026-02-01,FF\n", dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPM,R,1.8,80\nPW,R,1.8,80\n", buf);
    char map[1000] = "label,model\n";
    for (int m = 0; m < NMK; m++) {
        size_t len = strlen(map);
        snprintf(map + len, sizeof map - len, "%s,%s\n", lab_labels[m], right_labels[m]);
    }
    char mp[400];
    file_in(mp, sizeof mp, tmpdir, "labmap.csv");
    write_text(mp, map);
    import_dir(db, dir);
    import_csvs(db, dir);
    size_t nrows;
    pl_err err;
    assert_int_equal(ingest_markers_csv(db, mp, "lab", &nrows, &err), PL_OK);
    assert_int_equal(sqlite3_exec(db, "UPDATE session SET marker_map_id = (SELECT id FROM marker_map WHERE name = 'lab')",
                                  NULL, NULL, NULL), SQLITE_OK);

    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_EPARTIAL);
    assert_int_equal(st.trials, 6);
    assert_int_equal(st.failed, 3);
    assert_int_equal(st.computed, 3);
    assert_int_equal(st.no_events, 1);
    char *r = q_text(db, "SELECT reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%b_no_relb.c3d'");
    assert_non_null(strstr(r, "missing marker(s) RELB"));
    free(r);
    r = q_text(db, "SELECT reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%d_jump.c3d'");
    assert_non_null(strstr(r, "absurd data: marker RFIN jumps"));
    assert_non_null(strstr(r, "frames 89 and 90"));
    free(r);
    r = q_text(db, "SELECT reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%f_wrongmap.c3d'");
    assert_non_null(strstr(r, "missing marker(s) C7, T10"));
    assert_non_null(strstr(r, "marker map"));
    free(r);
    r = q_text(db, "SELECT events_status || ': ' || events_reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id "
                   "WHERE t.path LIKE '%c_no_fc.c3d'");
    assert_non_null(strstr(r, "missing: FC not found"));
    free(r);
    /* Nothing partial for the failed trials; kinematics without a cycle for the one without FC. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics WHERE status = 'failed' AND q IS NULL AND qd IS NULL "
                               "AND L4_m IS NULL AND ghjc_method IS NULL"), 3);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_event e JOIN trial_kinematics k USING (trial_id) "
                               "WHERE k.status = 'failed' OR k.events_status <> 'ok'"), 0);
    assert_int_equal(q_int(db, "SELECT count(DISTINCT trial_id) FROM cycle"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_summary"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id "
                               "WHERE t.path LIKE '%c_no_fc.c3d' AND k.q IS NOT NULL"), 1);
    /* The map's trial equals the plain one. */
    size_t n;
    double *qa = stored(db, trial_id(db, "a_good.c3d"), "q", &n);
    double *qe = stored(db, trial_id(db, "e_labmap.c3d"), "q", &n);
    for (size_t k = 0; k < n * 13; k++)
        KT_NEAR(qe[k], qa[k], 1e-12);
    free(qa);
    free(qe);
    /* Export of a failed trial says why. */
    FILE *out = fopen("/dev/null", "w");
    assert_int_equal(compute_kin_export_csv(db, trial_id(db, "d_jump.c3d"), out, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "absurd data"));
    fclose(out);
    /* Re-running recomputes nothing; failed trials are remembered too. */
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.unchanged, 6);
    db_close(db);
}

/* A range-of-motion trial in the session gives the functional GHJC to every trial of it. */
static void test_functional_ghjc(void **state)
{
    (void)state;
    char dir[300], f[400], buf[2000];
    sqlite3 *db = fresh("ghjc", dir, sizeof dir);
    synth s = synth_default();
    s.ghjc_fixed = 1;
    file_in(f, sizeof f, dir, "s1_pitch.c3d");
    write_trial(f, &s);
    s.kind = 2;
    s.plate = 0;
    file_in(f, sizeof f, dir, "s1_rom.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf, "file,pitcher,session_date,kind,pitch_type\n%s/s1_pitch.c3d,PG,2026-03-01,pitch,FF\n%s/s1_rom.c3d,PG,2026-03-01,rom,\n",
             dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPG,R,1.8,80\n", buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 2);
    long long rom = trial_id(db, "s1_rom.c3d"), pitch = trial_id(db, "s1_pitch.c3d");
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM trial_kinematics WHERE ghjc_method = 'functional' AND ghjc_trial_id = %lld", rom);
    assert_int_equal(q_int(db, sql), 2);
    snprintf(sql, sizeof sql, "SELECT events_status FROM trial_kinematics WHERE trial_id = %lld", rom);
    char *e = q_text(db, sql);
    assert_string_equal(e, "not_pitch");
    free(e);
    /* A centre fitted from float32 markers is off by ~1e-6 m or less; on the 0.3 m upper arm
     * that turns the humerus by ~3e-6 rad, so the pitch's angles are within 1e-4 rad. */
    size_t n;
    double *q = stored(db, pitch, "q", &n);
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 10; k++)
            KT_NEAR(q[i * 13 + 3 + (size_t)k], angle(0, k, (double)i / RATE), 1e-4);
    free(q);
    KT_NEAR(q_double(db, "SELECT L4_m FROM trial_kinematics WHERE ghjc_method = 'functional' LIMIT 1"), L4, 1e-5);
    /* The trial-mean GHJC in the trunk frame is the fixed point the markers were built on. */
    snprintf(sql, sizeof sql, "SELECT ghjc_trunk_x_m FROM trial_kinematics WHERE trial_id = %lld", pitch);
    KT_NEAR(q_double(db, sql), GHJC_FIXED_T[0], 1e-5);
    snprintf(sql, sizeof sql, "SELECT ghjc_trunk_y_m FROM trial_kinematics WHERE trial_id = %lld", pitch);
    KT_NEAR(q_double(db, sql), GHJC_FIXED_T[1], 1e-5);
    snprintf(sql, sizeof sql, "SELECT ghjc_trunk_z_m FROM trial_kinematics WHERE trial_id = %lld", pitch);
    KT_NEAR(q_double(db, sql), GHJC_FIXED_T[2], 1e-5);
    db_close(db);
}

/* Unchanged inputs are skipped, a changed parameter recomputes, --force recomputes. */
static void test_skip_and_recompute(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("skip", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "k1.c3d");
    write_trial(f, &s);
    file_in(f, sizeof f, dir, "k2.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 2);
    char *t1 = q_text(db, "SELECT computed_at || param_hash FROM trial_kinematics ORDER BY trial_id LIMIT 1");
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 0);
    assert_int_equal(st.unchanged, 2);
    char *t2 = q_text(db, "SELECT computed_at || param_hash FROM trial_kinematics ORDER BY trial_id LIMIT 1");
    assert_string_equal(t1, t2);
    free(t2);
    set_param(db, "filter_cutoff_hz", 12);
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 2);
    KT_NEAR(q_double(db, "SELECT min(filter_cutoff_hz) FROM trial_kinematics"), 12, 0);
    t2 = q_text(db, "SELECT computed_at || param_hash FROM trial_kinematics ORDER BY trial_id LIMIT 1");
    assert_string_not_equal(t1, t2);
    free(t1);
    free(t2);
    assert_int_equal(compute(db, 1, &st), PL_OK);
    assert_int_equal(st.computed, 2);
    /* A good row stored before the kinematics stored landmarks (016_kin_landmarks.sql) is
     * computed again, the other one is left. */
    assert_int_equal(sqlite3_exec(db, "UPDATE trial_kinematics SET landmark_note = NULL, rsac_trunk_x_m = NULL "
                                      "WHERE trial_id = (SELECT min(trial_id) FROM trial_kinematics)", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 1);
    assert_int_equal(st.unchanged, 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics WHERE landmark_note = 'markers' AND "
                               "rsac_trunk_x_m IS NOT NULL"), 2);
    /* One trial only. */
    compute_kin_options o = {.trial_id = trial_id(db, "k2.c3d"), .force = 1, .jobs = 1, .msg = quiet()};
    pl_err err;
    assert_int_equal(compute_kin(db, &o, &st, &err), PL_OK);
    assert_int_equal(st.trials, 1);
    assert_int_equal(st.computed, 1);
    o.trial_id = 4242;
    assert_int_equal(compute_kin(db, &o, &st, &err), PL_ENOTFOUND);
    db_close(db);
}

/* Parameter sets the leaves refuse stop the batch before any trial is touched. */
static void test_bad_params(void **state)
{
    (void)state;
    char dir[300];
    sqlite3 *db = fresh("params", dir, sizeof dir);
    compute_kin_stats st;
    set_param(db, "filter_order", 3);
    assert_int_equal(compute(db, 0, &st), PL_EDATA);
    set_param(db, "filter_order", 4);
    set_param(db, "max_gap", -1);
    assert_int_equal(compute(db, 0, &st), PL_EDATA);
    set_param(db, "max_gap", 10);
    set_param(db, "filter_cutoff_hz", -5);
    assert_int_equal(compute(db, 0, &st), PL_EDATA);
    set_param(db, "filter_cutoff_hz", 15);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET text_value = 'magic' WHERE name = 'deriv_method'", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(compute(db, 0, &st), PL_EDATA);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET text_value = 'central' WHERE name = 'deriv_method'", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.trials, 0);
    db_close(db);
}

/* The smoothing-spline derivative and landmark registration: the options are honoured and
 * stored.  With the filter off the spline at deriv_spline_cutoff_hz = 40 Hz passes the slow
 * motion (below 3 Hz: gain 1 / (1 + (f / 40)^4 / ...) within 1e-4) so velocities stay within
 * 0.02 rad/s of the analytic ones away from the ends; landmark registration puts MER and BR at
 * the stored percentages. */
static void test_options(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("options", dir, sizeof dir);
    synth s = synth_default();
    s.kind = 1;
    file_in(f, sizeof f, dir, "slow.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    set_param(db, "deriv_spline_cutoff_hz", 40);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET text_value = 'spline' WHERE name = 'deriv_method'", NULL, NULL, NULL),
                     SQLITE_OK);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    char *m = q_text(db, "SELECT deriv_method FROM trial_kinematics");
    assert_string_equal(m, "spline");
    free(m);
    size_t n;
    double *qd = stored(db, trial_id(db, "slow.c3d"), "qd", &n);
    for (size_t i = 20; i + 20 < n; i++)
        for (int k = 0; k < 10; k++) {
            double t = (double)i / RATE;
            KT_NEAR(qd[i * 13 + 3 + (size_t)k], (angle(1, k, t + 1e-6) - angle(1, k, t - 1e-6)) / 2e-6, 0.02);
        }
    free(qd);
    db_close(db);
}


/* Other event sources: C3D foot-strike and release events (no plate, no ball markers), the
 * wrist-speed estimate of BR (flagged), and the lead-foot plate of two (the rear foot's plate
 * is loaded from the first frame, the lead foot's from FC_SAMPLE). */
static void test_event_sources(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("events", dir, sizeof dir);
    synth s = synth_default();
    s.plate = 0;
    s.no_ball = 1;
    s.fc_event = s.release_event = 1;
    file_in(f, sizeof f, dir, "e1_c3d.c3d");
    write_trial(f, &s);
    s.release_event = 0;
    file_in(f, sizeof f, dir, "e2_wrist.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.two_plates = 1;
    file_in(f, sizeof f, dir, "e3_plates.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 3);
    assert_int_equal(st.no_events, 0);
    long long e1 = trial_id(db, "e1_c3d.c3d"), e2 = trial_id(db, "e2_wrist.c3d"), e3 = trial_id(db, "e3_plates.c3d");
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'FC' AND method = 'c3d_event'", e1);
    assert_int_equal(q_int(db, sql), FC_FRAME + 3);
    snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'BR' AND method = 'c3d_event' "
                              "AND estimated = 0", e1);
    assert_int_equal(q_int(db, sql), BR_FRAME + 2);
    /* Without a release: the frame of peak wrist-centre speed from FC on (br_wrist_lag_s = 0),
     * found here from the analytic wrist centre. */
    size_t peak = FC_FRAME + 3;
    double vmax = -1;
    for (size_t i = FC_FRAME + 3; i + 1 < NF; i++) {
        double a[NMK][3], b[NMK][3], w[3];
        markers_at(0, i - 1, 0, a, NULL);
        markers_at(0, i + 1, 0, b, NULL);
        for (int r = 0; r < 3; r++)
            w[r] = ((b[K_RWRA][r] + b[K_RWRB][r]) - (a[K_RWRA][r] + a[K_RWRB][r])) / 2 * RATE / 2;
        double v = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        if (v > vmax) {
            vmax = v;
            peak = i;
        }
    }
    snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'BR' AND method = 'wrist_speed_lag' "
                              "AND estimated = 1", e2);
    assert_int_equal(q_int(db, sql), (long long)peak);
    snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'FC' AND method = 'force_plate'", e3);
    assert_int_equal(q_int(db, sql), FC_FRAME);
    db_close(db);
}

/* Landmark registration puts MER and BR at cycle_landmark_mer_pct and _br_pct: the cycle point
 * at those percentages is the full-rate value at the event's frame. */
static void test_landmark_cycle(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("landmark", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "lm.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    set_param(db, "cycle_landmark_mer_pct", 40);
    set_param(db, "cycle_landmark_br_pct", 70);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET text_value = 'landmark' WHERE name = 'cycle_registration'",
                                  NULL, NULL, NULL), SQLITE_OK);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    KT_NEAR(q_double(db, "SELECT pct FROM trial_event WHERE event = 'MER'"), 40, 0);
    KT_NEAR(q_double(db, "SELECT pct FROM trial_event WHERE event = 'BR'"), 70, 0);
    size_t mer = analytic_extremum(0, FC_FRAME, BR_FRAME, -1);
    /* The cycle series' grid: 2^-17 of its columns' largest magnitudes, at most 3.3 rad here. */
    KT_NEAR(q_double(db, "SELECT gh_rotation FROM cycle WHERE point = 40"), angle(0, 5, (double)mer / RATE),
            1e-6 + 7.63e-6 * 3.3);
    KT_NEAR(q_double(db, "SELECT elbow_flexion FROM cycle WHERE point = 70"), angle(0, 6, BR_FRAME / RATE),
            1e-6 + 7.63e-6 * 3.3);
    char *r = q_text(db, "SELECT cycle_registration FROM trial_kinematics");
    assert_string_equal(r, "landmark");
    free(r);
    db_close(db);
}

/* More per-trial failures: two labels naming one model marker, a trial of two frames; and a
 * range-of-motion trial without motion leaves the session on the offset GHJC, saying why. */
static void test_more_bad_input(void **state)
{
    (void)state;
    char dir[300], f[400], buf[2000];
    sqlite3 *db = fresh("bad2", dir, sizeof dir);
    synth s = synth_default();
    s.extra_rsho = 1;
    file_in(f, sizeof f, dir, "twice.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.frames = 2;
    s.plate = 0;
    file_in(f, sizeof f, dir, "short.c3d");
    write_trial(f, &s);
    s = synth_default();
    file_in(f, sizeof f, dir, "q_pitch.c3d");
    write_trial(f, &s);
    s = synth_default();
    s.kind = 3;
    s.plate = 0;
    s.frames = 40;
    file_in(f, sizeof f, dir, "q_static.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf, "file,pitcher,session_date,kind,pitch_type\n%s/q_pitch.c3d,PQ,2026-04-01,pitch,FF\n%s/q_static.c3d,PQ,2026-04-01,static,\n",
             dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPQ,R,1.8,80\n", buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_EPARTIAL);
    assert_int_equal(st.failed, 2);
    char *r = q_text(db, "SELECT reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%twice.c3d'");
    assert_non_null(strstr(r, "both map to RSAC"));
    free(r);
    r = q_text(db, "SELECT reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%short.c3d'");
    assert_non_null(strstr(r, "2 frames: too few"));
    free(r);
    r = q_text(db, "SELECT ghjc_method || ': ' || ghjc_note FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id "
                   "WHERE t.path LIKE '%q_pitch.c3d'");
    assert_non_null(strstr(r, "offset: trial "));
    assert_non_null(strstr(r, "too little motion"));
    free(r);
    db_close(db);
}

/* A marker whose stored bytes do not decode (the header intact, the compressed payload cut
 * short): the workers decode the markers, and the trial fails naming the marker and the
 * codec's reason, as when the reader decoded them; the other trial of the session computes. */
static void test_marker_not_decoding(void **state)
{
    (void)state;
    char dir[300], f[400], buf[2000];
    sqlite3 *db = fresh("undecodable", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "cut.c3d");
    write_trial(f, &s);
    file_in(f, sizeof f, dir, "whole.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf, "file,pitcher,session_date,kind,pitch_type\n%s/cut.c3d,PU,2026-04-01,pitch,FF\n"
             "%s/whole.c3d,PU,2026-04-01,pitch,FF\n", dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPU,R,1.8,80\n", buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    assert_int_equal(sqlite3_exec(db, "UPDATE marker SET samples = substr(samples, 1, 40) WHERE label = 'RELB' AND "
                                      "trial_id = (SELECT id FROM trial WHERE path LIKE '%cut.c3d')", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_changes(db), 1);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_EPARTIAL);
    assert_int_equal(st.failed, 1);
    assert_int_equal(st.computed, 1);
    char want[200];
    snprintf(want, sizeof want, "marker RELB: %s", blob_strerror(BLOB_E_CORRUPT));
    char *r = q_text(db, "SELECT status || ': ' || reason FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id "
                         "WHERE t.path LIKE '%cut.c3d'");
    assert_non_null(strstr(r, "failed: "));
    assert_non_null(strstr(r, want));
    free(r);
    r = q_text(db, "SELECT status FROM trial_kinematics k JOIN trial t ON t.id = k.trial_id WHERE t.path LIKE '%whole.c3d'");
    assert_string_equal(r, "ok");
    free(r);
    db_close(db);
}

/* Trunk rotation is measured against the session's throw direction: the scene turned by
 * +90 deg about lab Z in a '+Y' session gives the '+X' angles, and its mirror image, a
 * left-hander throwing along -Y, gives them too (mirrored, -Y becomes +Y). */
static void test_throw_direction(void **state)
{
    (void)state;
    char dir[300], f[400], buf[2000];
    sqlite3 *db = fresh("heading", dir, sizeof dir);
    synth s = synth_default();
    file_in(f, sizeof f, dir, "h_x.c3d");
    write_trial(f, &s);
    s.rot90 = 1;
    file_in(f, sizeof f, dir, "h_y.c3d");
    write_trial(f, &s);
    s.left = 1;
    file_in(f, sizeof f, dir, "h_yl.c3d");
    write_trial(f, &s);
    snprintf(buf, sizeof buf, "file,pitcher,session_date,pitch_type\n%s/h_x.c3d,HX,2026-05-01,FF\n%s/h_y.c3d,HY,2026-05-01,FF\n"
                              "%s/h_yl.c3d,HL,2026-05-01,FF\n", dir, dir, dir);
    write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nHX,R,1.8,80\nHY,R,1.8,80\nHL,L,1.8,80\n", buf);
    import_dir(db, dir);
    import_csvs(db, dir);
    /* The left-hander is the turned right-hander reflected in the lab's X-Z plane, so he
     * throws along -Y. */
    assert_int_equal(sqlite3_exec(db, "UPDATE session SET throw_direction = CASE (SELECT code FROM pitcher p WHERE "
                                      "p.id = pitcher_id) WHEN 'HY' THEN '+Y' WHEN 'HL' THEN '-Y' ELSE '+X' END",
                                  NULL, NULL, NULL), SQLITE_OK);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.computed, 3);
    size_t n;
    double *qx = stored(db, trial_id(db, "h_x.c3d"), "q", &n);
    double *qy = stored(db, trial_id(db, "h_y.c3d"), "q", &n);
    double *ql = stored(db, trial_id(db, "h_yl.c3d"), "q", &n);
    for (size_t i = 0; i < n; i++) {
        for (size_t k = 3; k < 13; k++) {
            KT_NEAR(qy[i * 13 + k], qx[i * 13 + k], 2e-6);
            KT_NEAR(ql[i * 13 + k], qy[i * 13 + k], 1e-9);
        }
        /* The trunk origin is a lab position: turned with the scene. */
        KT_NEAR(qy[i * 13 + 0], -qx[i * 13 + 1], 1e-6);
        KT_NEAR(qy[i * 13 + 1], qx[i * 13 + 0], 1e-6);
    }
    free(qx);
    free(qy);
    free(ql);
    db_close(db);
}

/* FC without a plate or a C3D event: from the lead foot's markers (MODEL.md 7), the first frame
 * after the leg lift (the highest mean heel/toe height) at which both markers' speed, by
 * central differences, is below fc_foot_speed_mps after having reached it; computed here
 * from the analytic foot path. */
static void test_fc_from_foot_markers(void **state)
{
    (void)state;
    char dir[300], f[400];
    sqlite3 *db = fresh("feet", dir, sizeof dir);
    synth s = synth_default();
    s.plate = 0;
    s.feet = 1;
    file_in(f, sizeof f, dir, "feet.c3d");
    write_trial(f, &s);
    import_dir(db, dir);
    set_param(db, "filter_cutoff_hz", 0);
    compute_kin_stats st;
    assert_int_equal(compute(db, 0, &st), PL_OK);
    assert_int_equal(st.no_events, 0);
    size_t lift = 0, fc = 0;
    double best = -1;
    for (size_t i = 0; i < NF; i++) {
        double h[3];
        foot_at(i, h);
        if (h[2] > best) {
            best = h[2];
            lift = i;
        }
    }
    int fast = 0;
    for (size_t i = lift + 1; i + 1 < NF && !fc; i++) {
        double a[3], b[3], v = 0;
        foot_at(i - 1, a);
        foot_at(i + 1, b);
        for (int r = 0; r < 3; r++)
            v += ((b[r] - a[r]) * RATE / 2) * ((b[r] - a[r]) * RATE / 2);
        v = sqrt(v);
        if (v >= 0.2)
            fast = 1;
        else if (fast)
            fc = i;
    }
    assert_true(fc > lift + 10);
    assert_int_equal(q_int(db, "SELECT frame FROM trial_event WHERE event = 'FC' AND method = 'marker_speed'"), (long long)fc);
    db_close(db);
}

/* A read error is not the end of the rows: a table the stage reads replaced by a view whose
 * rows fail as SQLite steps to them (json() of a non-JSON text raises "malformed JSON")
 * stops the stage with the read and SQLite's message, and stores nothing.  Read as "no more
 * rows" instead, the events would vanish and the trial compute without them. */
static void test_read_errors(void **state)
{
    (void)state;
    static const struct { const char *table, *columns, *what; } cases[] = {
        {"event", "id, trial_id, CASE WHEN json_valid('x') THEN label ELSE json('x') END AS label, context, time_s, "
                  "frame, source", "reading C3D events"},
        {"marker", "id, trial_id, idx, CASE WHEN json_valid('x') THEN label ELSE json('x') END AS label, bare_label, "
                   "model_name, point_kind, n_valid, samples", "reading markers"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char dir[300], f[400], buf[800], sql[600];
        sqlite3 *db = fresh(k ? "rerr_m" : "rerr_e", dir, sizeof dir);
        synth s = synth_default();
        s.fc_event = 1;
        file_in(f, sizeof f, dir, "t.c3d");
        write_trial(f, &s);
        snprintf(buf, sizeof buf, "file,pitcher,session_date,pitch_type\n%s/t.c3d,PE,2026-04-01,FF\n", dir);
        write_subjects_and_trials(dir, "pitcher,throws,height_m,mass_kg\nPE,R,1.8,80\n", buf);
        import_dir(db, dir);
        import_csvs(db, dir);
        snprintf(sql, sizeof sql, "ALTER TABLE %s RENAME TO %s_rows; CREATE VIEW %s AS SELECT %s FROM %s_rows;",
                 cases[k].table, cases[k].table, cases[k].table, cases[k].columns, cases[k].table);
        assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
        compute_kin_options o = {.jobs = 1, .msg = quiet()};
        compute_kin_stats st;
        pl_err err;
        pl_clear(&err);
        int rc = compute_kin(db, &o, &st, &err);
        assert_true(rc != PL_OK && rc != PL_EPARTIAL);
        if (!strstr(err.msg, cases[k].what) || !strstr(err.msg, "malformed JSON"))
            fail_msg("message \"%s\" lacks \"%s\" or SQLite's", err.msg, cases[k].what);
        assert_int_equal(q_int(db, "SELECT count(*) FROM trial_kinematics"), 0);
        db_close(db);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_motion_is_pitch_like),
        cmocka_unit_test(test_pitch_exact),
        cmocka_unit_test(test_noise_filtered),
        cmocka_unit_test(test_left_handed_mirror),
        cmocka_unit_test(test_gaps),
        cmocka_unit_test(test_bad_input_batch),
        cmocka_unit_test(test_functional_ghjc),
        cmocka_unit_test(test_skip_and_recompute),
        cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_options),
        cmocka_unit_test(test_event_sources),
        cmocka_unit_test(test_landmark_cycle),
        cmocka_unit_test(test_more_bad_input),
        cmocka_unit_test(test_throw_direction),
        cmocka_unit_test(test_marker_not_decoding),
        cmocka_unit_test(test_fc_from_foot_markers),
        cmocka_unit_test(test_lab_marker_sets),
        cmocka_unit_test(test_lower_body),
        cmocka_unit_test(test_read_errors),
    };
    return cmocka_run_group_tests(tests, setup, getenv("KEEP_TMP") ? NULL : teardown);
}
