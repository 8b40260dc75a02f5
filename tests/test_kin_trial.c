/* test_kin_trial.c - the kinematics of one trial on plain arrays (src/kin/trial.h), without
 * SQLite, against the ground truth of the synthetic cohort (src/synth): a noise-free pitch
 * and its pitcher's model trial, the markers handed over as the stage hands them.
 *   - the functional GHJC of the model trial, then the pitch: the GHJC in the trunk frame,
 *     the angles, the upper-arm length and the events are the generator's;
 *   - the velocities are central differences of the angles (computed here from the truth);
 *   - the trial-mean RSAC, CLAV and RSAA in the trunk frame equal the markers taken into the
 *     generator's trunk frame (rotations composed here, MODEL.md 3: R_T = Ry(tilt) Rx(-lean)
 *     Rz(rot));
 *   - without the shoulder cluster (Plug-in-Gait / OBP marker sets) the GHJC is the offset
 *     and RSAA sits at the pose_rsaa offset from the trial-mean GHJC, RSAC and CLAV unchanged;
 *   - the mirror image of the trial, computed as a left-hander, gives the same results;
 *   - missing markers, too few frames and an absurd jump fail with their reason;
 *   - stored segment poses become the points the leaf filters;
 *   - the lead and rear feet's force plates. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kin/trial.h"
#include "kin_testutil.h"
#include "synth/synth.h"

typedef struct fixture {
    synth_cohort *cohort;
    synth_trial *pitch, *model;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    if (!f)
        return -1;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 1;
    o.type_mask = 1u << SYNTH_FF;
    o.pitches = 1;
    o.noise_m = 0;
    o.gap_probability = 0;
    o.left_fraction = 0;
    o.seed = 7;
    synth_error e;
    if (synth_cohort_alloc(&o, &f->cohort, &e) || synth_trial_pitch(f->cohort, 0, SYNTH_FF, 1, &f->pitch, &e) ||
        synth_trial_model(f->cohort, 0, &f->model, &e)) {
        synth_trial_free(f->pitch);
        synth_cohort_free(f->cohort);
        free(f);
        return -1;
    }
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    synth_trial_free(f->pitch);
    synth_trial_free(f->model);
    synth_cohort_free(f->cohort);
    free(f);
    return 0;
}

/* The defaults of model_param (002, 003, 008, 013), with the marker filter off (noise-free
 * markers: the angles must come back exactly). */
static kin_trial_params params(void)
{
    kin_trial_params p;
    memset(&p, 0, sizeof p);
    p.max_gap = 10;
    p.cutoff_hz = 0;
    p.filter_order = 4;
    p.spline = 0;
    p.spline_cutoff_hz = 15;
    p.ghjc_offset_factor = 0.17;
    p.ghjc_opts = KIN_GHJC_OPTS_DEFAULT;
    p.ev = (kin_events_params){20, 0.2, 0.25, 20, 0.05, 0.0, 0.1, 10};
    p.cycle_points = 101;
    p.landmark_mer_pct = 55;
    p.landmark_br_pct = 68;
    p.jump_max_m = 0.5;
    p.gravity = 9.81;
    p.grf_cutoff_hz = 40;
    p.pose_dims = (kin_segpose_dims){0.45, 0.15, 0.04, 0.03, 0.19};
    const double lm[3][3] = {{0.0, 0.0, 0.05}, {0.1, 0.18, 0.05}, {0.03, 0.0, 0.035}};
    memcpy(p.pose_lm, lm, sizeof lm);
    return p;
}

/* A trial's markers by model index (n x 3 each, owned) and its lead-plate Fz. */
typedef struct trial_arrays {
    double *mk[KIN_TRIAL_TM_COUNT];
    double *fz;
    kin_trial_input in;
} trial_arrays;

static void arrays_free(trial_arrays *a)
{
    for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++)
        free(a->mk[m]);
    free(a->fz);
}

/* Fills a from synth trial t; mirror: the mirror image (lab Y negated, computed as a
 * left-hander). */
static void arrays_of(const synth_trial *t, int mirror, trial_arrays *a)
{
    memset(a, 0, sizeof *a);
    size_t n = synth_trial_nframes(t), np = synth_trial_npoints(t);
    const double *pts = synth_trial_points(t);
    for (size_t k = 0; k < np; k++) {
        const char *label = synth_trial_label(t, k);
        for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++) {
            if (strcmp(label, kin_trial_marker_name(m)))
                continue;
            a->mk[m] = malloc(n * 3 * sizeof(double));
            assert_non_null(a->mk[m]);
            for (size_t i = 0; i < n; i++)
                for (size_t c = 0; c < 3; c++) {
                    double v = pts[(i * SYNTH_POINT_STRIDE + k) * 3 + c];
                    a->mk[m][3 * i + c] = mirror && c == 1 ? -v : v;
                }
        }
    }
    kin_trial_input *in = &a->in;
    in->n = n;
    in->rate = synth_trial_rate(t);
    in->is_pitch = synth_trial_kind(t) == SYNTH_KIND_PITCH;
    in->left = mirror;
    in->throw_dir[0] = 1;
    for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++)
        in->mk[m] = a->mk[m];
    size_t na = synth_trial_nanalog(t), apf = synth_trial_analog_per_frame(t);
    if (na > 0) {
        const float *an = synth_trial_analog(t);
        a->fz = malloc(n * apf * sizeof *a->fz);
        assert_non_null(a->fz);
        for (size_t s = 0; s < n * apf; s++)
            a->fz[s] = an[s * na + 2];
        in->fz = a->fz;
        in->n_analog = n * apf;
        in->analog_per_frame = apf;
    }
    in->mass_kg = in->height_m = NAN;
}

/* p in the generator's trunk frame at frame i of truth q: R_T' (p - o). */
static void truth_trunk(const double *q, const double p[3], double out[3])
{
    double ct = cos(q[3]), st = sin(q[3]), cl = cos(-q[4]), sl = sin(-q[4]), cr = cos(q[5]), sr = sin(q[5]);
    const double Ry[9] = {ct, 0, st, 0, 1, 0, -st, 0, ct};
    const double Rx[9] = {1, 0, 0, 0, cl, -sl, 0, sl, cl};
    const double Rz[9] = {cr, -sr, 0, sr, cr, 0, 0, 0, 1};
    double A[9], R[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            A[3 * r + c] = Ry[3 * r] * Rx[c] + Ry[3 * r + 1] * Rx[3 + c] + Ry[3 * r + 2] * Rx[6 + c];
        }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            R[3 * r + c] = A[3 * r] * Rz[c] + A[3 * r + 1] * Rz[3 + c] + A[3 * r + 2] * Rz[6 + c];
    for (int c = 0; c < 3; c++)
        out[c] = R[c] * (p[0] - q[0]) + R[3 + c] * (p[1] - q[1]) + R[6 + c] * (p[2] - q[2]);
}

/* The session's functional GHJC from the model trial. */
static kin_trial_ghjc session_fit(const fixture *f, kin_trial_ws *ws)
{
    kin_trial_params p = params();
    trial_arrays a;
    arrays_of(f->model, 0, &a);
    kin_ghjc_fit fit;
    char why[200] = "";
    int rc = kin_trial_ghjc_fit(&p, &a.in, ws, &fit, why, sizeof why);
    if (rc)
        print_error("GHJC fit: %s\n", why);
    assert_int_equal(rc, 0);
    arrays_free(&a);
    kin_trial_ghjc g = {.functional = 1};
    memcpy(g.centre, fit.centre, sizeof g.centre);
    return g;
}

static void test_pitch_against_truth(void **state)
{
    const fixture *f = *state;
    kin_trial_ws *ws = NULL;
    assert_int_equal(kin_trial_ws_alloc(&ws), 0);
    kin_trial_ghjc g = session_fit(f, ws);
    kin_trial_params p = params();
    trial_arrays a;
    arrays_of(f->pitch, 0, &a);
    a.in.ghjc = &g;
    kin_trial_result r;
    int rc = kin_trial_compute(&p, &a.in, ws, &r);
    if (rc)
        print_error("%s\n", r.reason);
    assert_int_equal(rc, 0);
    assert_true(r.ghjc_functional);
    assert_false(r.no_cluster);
    const size_t n = a.in.n;
    const double *tq = synth_trial_q(f->pitch);
    const synth_segments *seg = synth_trial_segments(f->pitch);
    for (int c = 0; c < 3; c++)
        KT_NEAR(r.ghjc_trunk[c], seg->ghjc_trunk[c], 1e-6);
    KT_NEAR(r.L[3], seg->L[3], 1e-6);
    KT_NEAR(r.L[4], seg->L[4], 1e-6);
    KT_NEAR(r.L[6], seg->L[6], 1e-6);
    /* Angles within 1e-5 rad of the truth (the GHJC fit's 1e-6 m over an upper arm of 0.3 m),
     * unwrapped as the generator's; velocities the central differences of the angles. */
    const double h = 1.0 / a.in.rate;
    for (size_t i = 0; i < n; i++) {
        assert_true(r.valid[i]);
        for (size_t c = 0; c < KIN_TRIAL_NQ; c++)
            KT_NEAR(r.q[i * KIN_TRIAL_NQ + c], tq[i * SYNTH_NQ + c], c < 3 ? 1e-6 : 1e-5);
        for (size_t c = 3; i > 0 && i + 1 < n && c < KIN_TRIAL_NQ; c++) {
            double d = (r.q[(i + 1) * KIN_TRIAL_NQ + c] - r.q[(i - 1) * KIN_TRIAL_NQ + c]) / (2 * h);
            KT_NEAR(r.qd[i * KIN_TRIAL_NQ + c], d, 1e-9 * (1 + fabs(d)));
        }
    }
    /* Events: FC and MER as the generator found them on the same noise-free signals; the
     * generator's BR is the first frame after the ball leaves the hand, MODEL.md 7's the first
     * at which the ball is br_distance_m further from it, at most a frame later at pitch
     * speeds (0.05 m at >= 12.5 m/s in 4 ms); MIR within 0.1 s of that BR. */
    const synth_events *ev = synth_trial_events(f->pitch);
    assert_true(r.events_ok);
    assert_int_equal(r.ev.ev[KIN_EVENTS_FC].frame, ev->fc);
    assert_int_equal(r.ev.ev[KIN_EVENTS_MER].frame, ev->mer);
    assert_in_range(r.ev.ev[KIN_EVENTS_BR].frame, ev->br, ev->br + 1);
    assert_in_range(r.ev.ev[KIN_EVENTS_MIR].frame, ev->mir > 0 ? ev->mir - 1 : 0, ev->mir + 1);
    const size_t mir = r.ev.ev[KIN_EVENTS_MIR].frame;
    KT_NEAR(r.pct[KIN_EVENTS_MER], 100.0 * (double)(ev->mer - ev->fc) / (double)(mir - ev->fc), 1e-12);
    assert_non_null(r.cycle);
    /* The cycle starts at FC and ends at MIR (GH axial angle, column 5). */
    KT_NEAR(r.cycle[5], r.q[ev->fc * KIN_TRIAL_NQ + 8], 1e-12);
    KT_NEAR(r.cycle[100 * 2 * KIN_TRIAL_NANG + 5], r.q[mir * KIN_TRIAL_NQ + 8], 1e-12);
    /* The landmarks: each marker in the generator's trunk frame, averaged over the trial. */
    const int lm[3] = {KIN_TRIAL_TM_RSAC, KIN_TRIAL_TM_CLAV, KIN_TRIAL_TM_RSAA};
    const double *got[3] = {r.rsac, r.clav, r.rsaa};
    assert_true(r.has_landmarks);
    assert_string_equal(r.landmark_note, "markers");
    for (int k = 0; k < 3; k++) {
        double sum[3] = {0, 0, 0}, first[3];
        for (size_t i = 0; i < n; i++) {
            double v[3];
            truth_trunk(&tq[i * SYNTH_NQ], &a.mk[lm[k]][3 * i], v);
            if (i == 0)
                memcpy(first, v, sizeof v);
            for (int c = 0; c < 3; c++) {
                KT_NEAR(v[c], first[c], 1e-9); /* a marker fixed in the trunk: R_T is right */
                sum[c] += v[c];
            }
        }
        for (int c = 0; c < 3; c++)
            KT_NEAR(got[k][c], sum[c] / (double)n, 1e-9);
    }

    /* The same trial without the shoulder cluster: the offset GHJC, RSAA at the pose_rsaa
     * offset from the trial-mean GHJC, RSAC and CLAV from the same markers and frames. */
    free(a.mk[KIN_TRIAL_TM_RSAA]);
    free(a.mk[KIN_TRIAL_TM_RSPC]);
    a.mk[KIN_TRIAL_TM_RSAA] = a.mk[KIN_TRIAL_TM_RSPC] = NULL;
    a.in.mk[KIN_TRIAL_TM_RSAA] = a.in.mk[KIN_TRIAL_TM_RSPC] = NULL;
    kin_trial_result r2;
    assert_int_equal(kin_trial_compute(&p, &a.in, ws, &r2), 0);
    assert_false(r2.ghjc_functional);
    assert_true(r2.no_cluster);
    assert_true(r2.has_landmarks);
    assert_non_null(strstr(r2.landmark_note, "no RSAA"));
    for (int c = 0; c < 3; c++) {
        KT_NEAR(r2.rsaa[c], r2.ghjc_trunk[c] + p.pose_lm[2][c], 0.0);
        KT_NEAR(r2.rsac[c], r.rsac[c], 0.0);
        KT_NEAR(r2.clav[c], r.clav[c], 0.0);
        KT_NEAR(r2.ghjc_trunk[c], seg->ghjc_trunk[c], 0.05); /* the offset is an estimate */
    }
    kin_trial_result_free(&r2);
    kin_trial_result_free(&r);
    arrays_free(&a);
    kin_trial_ws_free(ws);
}

/* The mirror image of the pitch computed as a left-hander's trial is the right-hander's:
 * mirroring negates one coordinate, which is exact, so the results are equal. */
static void test_mirror(void **state)
{
    const fixture *f = *state;
    kin_trial_ws *ws = NULL;
    assert_int_equal(kin_trial_ws_alloc(&ws), 0);
    kin_trial_ghjc g = session_fit(f, ws);
    kin_trial_params p = params();
    p.cutoff_hz = 15; /* with the filter this time */
    trial_arrays a, b;
    arrays_of(f->pitch, 0, &a);
    arrays_of(f->pitch, 1, &b);
    a.in.ghjc = b.in.ghjc = &g;
    kin_trial_result ra, rb;
    assert_int_equal(kin_trial_compute(&p, &a.in, ws, &ra), 0);
    assert_int_equal(kin_trial_compute(&p, &b.in, ws, &rb), 0);
    size_t n = a.in.n;
    for (size_t i = 0; i < n * KIN_TRIAL_NQ; i++) {
        KT_NEAR(rb.q[i], ra.q[i], 0.0);
        KT_NEAR(rb.qd[i], ra.qd[i], 0.0);
    }
    for (int c = 0; c < 3; c++) {
        KT_NEAR(rb.ghjc_trunk[c], ra.ghjc_trunk[c], 0.0);
        KT_NEAR(rb.rsac[c], ra.rsac[c], 0.0);
        KT_NEAR(rb.clav[c], ra.clav[c], 0.0);
        KT_NEAR(rb.rsaa[c], ra.rsaa[c], 0.0);
    }
    assert_int_equal(rb.ev.ev[KIN_EVENTS_BR].frame, ra.ev.ev[KIN_EVENTS_BR].frame);
    kin_trial_result_free(&ra);
    kin_trial_result_free(&rb);
    arrays_free(&a);
    arrays_free(&b);
    kin_trial_ws_free(ws);
}

/* kin_trial_compute_take, which works in the caller's marker arrays, gives kin_trial_compute's
 * results bit for bit (a right- and a left-hander, with gaps and the filter), takes every
 * array and frees it. */
static void test_take_same_results(void **state)
{
    const fixture *f = *state;
    kin_trial_ws *ws = NULL;
    assert_int_equal(kin_trial_ws_alloc(&ws), 0);
    kin_trial_ghjc g = session_fit(f, ws);
    kin_trial_params p = params();
    p.cutoff_hz = 15;
    for (int mirror = 0; mirror < 2; mirror++) {
        trial_arrays a, b;
        arrays_of(f->pitch, mirror, &a);
        arrays_of(f->pitch, mirror, &b);
        a.in.ghjc = b.in.ghjc = &g;
        const size_t n = a.in.n;
        /* A gap the fill bridges and one it does not, in both copies. */
        for (size_t i = 40; i < 44; i++)
            for (int c = 0; c < 3; c++)
                a.mk[KIN_TRIAL_TM_RELB][3 * i + (size_t)c] = b.mk[KIN_TRIAL_TM_RELB][3 * i + (size_t)c] = NAN;
        for (size_t i = 60; i < 90; i++)
            for (int c = 0; c < 3; c++)
                a.mk[KIN_TRIAL_TM_LKNE][3 * i + (size_t)c] = b.mk[KIN_TRIAL_TM_LKNE][3 * i + (size_t)c] = NAN;
        kin_trial_result ra, rb;
        assert_int_equal(kin_trial_compute(&p, &a.in, ws, &ra), 0);
        assert_int_equal(kin_trial_compute_take(&p, &b.in, b.mk, ws, &rb), 0);
        for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++)
            assert_null(b.mk[m]);
        assert_memory_equal(rb.q, ra.q, n * KIN_TRIAL_NQ * sizeof(double));
        assert_memory_equal(rb.qd, ra.qd, n * KIN_TRIAL_NQ * sizeof(double));
        assert_memory_equal(rb.qdd, ra.qdd, n * KIN_TRIAL_NQ * sizeof(double));
        assert_memory_equal(rb.omega, ra.omega, n * KIN_TRIAL_NSEG * 3 * sizeof(double));
        assert_memory_equal(rb.ghjc_path, ra.ghjc_path, n * 3 * sizeof(double));
        assert_memory_equal(rb.valid, ra.valid, n);
        assert_int_equal(rb.events_ok, ra.events_ok);
        assert_true(ra.events_ok);
        assert_memory_equal(rb.cycle, ra.cycle, p.cycle_points * 2 * KIN_TRIAL_NANG * sizeof(double));
        assert_memory_equal(rb.L, ra.L, sizeof ra.L);
        assert_memory_equal(rb.ghjc_trunk, ra.ghjc_trunk, sizeof ra.ghjc_trunk);
        assert_memory_equal(rb.rsac, ra.rsac, sizeof ra.rsac);
        assert_memory_equal(&rb.gaps, &ra.gaps, sizeof ra.gaps);
        assert_true(ra.gaps.gaps_filled > 0);
        for (int e = 0; e < KIN_EVENTS_N; e++)
            assert_int_equal(rb.ev.ev[e].frame, ra.ev.ev[e].frame);
        assert_int_equal(rb.has_lower, ra.has_lower);
        assert_memory_equal(&rb.lb.com, &ra.lb.com, sizeof ra.lb.com);
        kin_trial_result_free(&ra);
        kin_trial_result_free(&rb);
        arrays_free(&a);
        arrays_free(&b); /* its markers are NULL: freed by the leaf */
    }
    /* Arguments refused: the arrays are freed all the same. */
    trial_arrays c;
    arrays_of(f->pitch, 0, &c);
    c.in.n = 2;
    kin_trial_result rc;
    assert_int_equal(kin_trial_compute_take(&p, &c.in, c.mk, ws, &rc), -1);
    assert_true(rc.failed);
    for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++)
        assert_null(c.mk[m]);
    kin_trial_result_free(&rc);
    arrays_free(&c);
    kin_trial_ws_free(ws);
}

/* What cannot be computed says why. */
static void test_failures(void **state)
{
    const fixture *f = *state;
    kin_trial_ws *ws = NULL;
    assert_int_equal(kin_trial_ws_alloc(&ws), 0);
    kin_trial_params p = params();
    trial_arrays a;
    arrays_of(f->pitch, 0, &a);
    char why[400];
    assert_int_equal(kin_trial_missing(a.in.mk, "built-in marker names", why, sizeof why), 0);
    a.in.mk[KIN_TRIAL_TM_RWRB] = NULL;
    assert_int_equal(kin_trial_missing(a.in.mk, "built-in marker names", why, sizeof why), 1);
    assert_string_equal(why, "missing marker(s) RWRB (built-in marker names): no wrist centre WJC and forearm frame F "
                             "(from RWRA RWRB), no hand frame W (from RWRA RWRB RFIN)");
    a.in.mk[KIN_TRIAL_TM_RWRB] = a.mk[KIN_TRIAL_TM_RWRB];
    kin_ghjc_fit fit;
    a.in.mk[KIN_TRIAL_TM_RSPC] = NULL;
    assert_int_equal(kin_trial_ghjc_fit(&p, &a.in, ws, &fit, why, sizeof why), -1);
    assert_string_equal(why, "no shoulder cluster (RSAA, RSPC) for the functional fit");
    a.in.mk[KIN_TRIAL_TM_RSPC] = a.mk[KIN_TRIAL_TM_RSPC];
    kin_trial_result r;
    /* A marker jumping 1 m between two frames. */
    a.mk[KIN_TRIAL_TM_RFIN][3 * 50 + 2] += 1.0;
    assert_int_equal(kin_trial_compute(&p, &a.in, ws, &r), -1);
    assert_true(r.failed);
    assert_non_null(strstr(r.reason, "absurd data: marker RFIN jumps"));
    kin_trial_result_free(&r);
    a.mk[KIN_TRIAL_TM_RFIN][3 * 50 + 2] -= 1.0;
    a.in.n = 2;
    assert_int_equal(kin_trial_compute(&p, &a.in, ws, &r), -1);
    assert_true(r.failed);
    kin_trial_result_free(&r);
    assert_int_equal(kin_trial_compute(&p, &a.in, NULL, &r), -1);
    kin_trial_result_free(&r);
    kin_trial_result_free(NULL);
    kin_trial_ws_free(NULL);
    assert_null(kin_trial_marker_name(KIN_TRIAL_TM_COUNT));
    assert_string_equal(kin_trial_marker_name(KIN_TRIAL_TM_RSAA), "RSAA");
    arrays_free(&a);
    kin_trial_ws_free(ws);
}

/* Stored poses as the leaf takes them: with the model's axes a pose of axes (x, y, z) and
 * origin o gives the points o, o + x, o + y, o + z; its origin alone for origin_only; NaN
 * where the pose is unreliable. */
static void test_pose_points(void **state)
{
    (void)state;
    const float rows[2][13] = {{0, 1, 0, -1, 0, 0, 0, 0, 1, 0.25f, -0.5f, 1.125f, 3},
                               {1, 0, 0, 0, 1, 0, 0, 0, 1, 0.75f, 0.5f, 1.5f, -1}};
    double pts[2 * 12], org[2 * 3];
    kin_trial_pose_points(&rows[0][0], 2, KIN_SEGPOSE_AXES_MODEL, 0, pts);
    kin_trial_pose_points(&rows[0][0], 2, KIN_SEGPOSE_AXES_MODEL, 1, org);
    const double want[12] = {0.25, -0.5, 1.125, 0.25, 0.5, 1.125, -0.75, -0.5, 1.125, 0.25, -0.5, 2.125};
    for (int k = 0; k < 12; k++) {
        KT_NEAR(pts[k], want[k], 1e-15);
        assert_true(isnan(pts[12 + k]));
    }
    for (int k = 0; k < 3; k++) {
        KT_NEAR(org[k], want[k], 0.0);
        assert_true(isnan(org[3 + k]));
    }
}

/* Which plate is under which foot: the lead foot's plate is loaded last, the rear foot's
 * first (written here as step functions of the sample index). */
static void test_plates(void **state)
{
    (void)state;
    enum { N = 400 };
    static double rear[N], lead[N], never[N], late[N], rear3[N * 3], lead3[N * 3], short3[100 * 3];
    for (size_t s = 0; s < N; s++) {
        rear[s] = -650.0;                 /* a plate whose z axis points down */
        lead[s] = s >= 300 ? 900.0 : 0.0;
        never[s] = 5.0;
        late[s] = s >= 300 ? 30.0 : 0.0; /* the same onset as lead */
        for (int c = 0; c < 3; c++) {
            rear3[3 * s + (size_t)c] = c == 2 ? 650.0 : 10.0;
            lead3[3 * s + (size_t)c] = c == 2 && s >= 300 ? 900.0 : 0.0;
        }
    }
    for (size_t s = 0; s < 100; s++)
        for (int c = 0; c < 3; c++)
            short3[3 * s + (size_t)c] = c == 2 ? 700.0 : 0.0;
    const size_t n[4] = {N, N, N, N};
    const double *a[4] = {NULL, rear, lead, never};
    assert_int_equal(kin_trial_lead_plate(a, n, 4, 20.0), 2);
    const double *b[3] = {lead, rear, never};
    assert_int_equal(kin_trial_lead_plate(b, n, 3, 20.0), 0);
    const double *c[2] = {never, never};
    assert_int_equal(kin_trial_lead_plate(c, n, 2, 20.0), 0);
    const double *d[2] = {lead, late};
    assert_int_equal(kin_trial_lead_plate(d, n, 2, 20.0), 1);
    const double *e[1] = {NULL};
    assert_int_equal(kin_trial_lead_plate(e, n, 1, 20.0), -1);
    int pick[2];
    const double *g[3] = {rear3, lead3, NULL};
    kin_trial_foot_plates(g, n, 3, 20.0, pick);
    assert_int_equal(pick[0], 1);
    assert_int_equal(pick[1], 0);
    const double *h[2] = {lead3, rear3};
    kin_trial_foot_plates(h, n, 2, 20.0, pick);
    assert_int_equal(pick[0], 0);
    assert_int_equal(pick[1], 1);
    const size_t m[2] = {100, N};
    const double *k[2] = {short3, lead3};
    kin_trial_foot_plates(k, m, 2, 20.0, pick);
    assert_int_equal(pick[0], 1);
    assert_int_equal(pick[1], -1); /* another length than the lead's */
    const double *z[1] = {lead3};
    kin_trial_foot_plates(z, n, 1, 1000.0, pick);
    assert_int_equal(pick[0], -1);
    assert_int_equal(pick[1], -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pitch_against_truth),
        cmocka_unit_test(test_mirror),
        cmocka_unit_test(test_failures),
        cmocka_unit_test(test_take_same_results),
        cmocka_unit_test(test_pose_points),
        cmocka_unit_test(test_plates),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
