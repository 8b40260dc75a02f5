/* test_events.c - pitch events FC, MER, BR, MIR (src/kin/events.c, MODEL.md 7).
 *
 * A synthetic trial is built here with every event at a known frame: a force-plate step at
 * a known analog sample, a GH axial angle with its minimum and its post-release maximum at
 * known frames (and decoys outside the windows), ball markers leaving the hand at a known
 * frame, a foot that stops at a known frame, a wrist whose speed peaks at a known frame. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "kin_testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/events.h"

#define N 400
#define RATE 200.0
#define APF 10          /* 2000 Hz analog */
#define K_FC 1234       /* first analog sample above threshold -> frame 123 */
#define F_FC 123
#define F_MER 250
#define F_BR 262
#define F_MIR 275

typedef struct {
    double fz[N * APF];
    double gh[N];
    double hand[3 * N], ball1[3 * N], ball2[3 * N];
    double heel[3 * N], toe[3 * N];
    double wrist[3 * N];
    kin_events_input in;
    kin_events_params p;
} trial;

static trial *make_trial(void)
{
    trial *t = calloc(1, sizeof *t);
    assert_non_null(t);
    for (size_t k = 0; k < N * APF; k++)
        t->fz[k] = k < K_FC ? 7.0 * sin(0.37 * (double)k) : -600.0 - 50.0 * sin(0.01 * (double)k);
    for (size_t i = 0; i < N; i++) {
        double d = (double)i;
        if (i < 40)
            t->gh[i] = -3.4; /* before FC: lower than MER, must be ignored */
        else if (i <= F_BR)
            t->gh[i] = -2.9 + 0.002 * (d - F_MER) * (d - F_MER);
        else if (i < 300)
            t->gh[i] = 1.1 - 0.003 * (d - F_MIR) * (d - F_MIR);
        else
            t->gh[i] = 1.5; /* after the MIR window: higher, must be ignored */
        /* hand end moving along a curve; the ball 3 cm (wobbling) from it until BR */
        double hx = 0.5 + 0.01 * d, hy = 0.2 * sin(0.02 * d), hz = 1.5 + 0.1 * cos(0.03 * d);
        t->hand[3 * i] = hx;
        t->hand[3 * i + 1] = hy;
        t->hand[3 * i + 2] = hz;
        double off = 0.03 + 0.004 * sin(1.3 * d);
        if (i >= F_BR)
            off += 0.2 * (d - (F_BR - 1));
        double cx = hx + off, cy = hy, cz = hz;
        t->ball1[3 * i] = cx;
        t->ball1[3 * i + 1] = cy + 0.02;
        t->ball1[3 * i + 2] = cz;
        t->ball2[3 * i] = cx;
        t->ball2[3 * i + 1] = cy - 0.02;
        t->ball2[3 * i + 2] = cz;
        /* lead foot: rises 60..85, holds still at the top 85..95, strides 95..122, stops */
        double x, z;
        if (i < 60) {
            x = 0.0;
            z = 0.05;
        } else if (i < 85) {
            x = 0.0;
            z = 0.05 + 0.3 * (d - 60.0) / 25.0;
        } else if (i <= 95) {
            x = 0.0;
            z = 0.35;
        } else if (i <= 122) {
            x = 2.0 / RATE * (d - 95.0);
            z = 0.35 - 0.30 * (d - 95.0) / 27.0;
        } else {
            x = 2.0 / RATE * 27.0;
            z = 0.05;
        }
        t->heel[3 * i] = x;
        t->heel[3 * i + 1] = 0.1;
        t->heel[3 * i + 2] = z;
        t->toe[3 * i] = x + 0.2;
        t->toe[3 * i + 1] = 0.1;
        t->toe[3 * i + 2] = z;
    }
    /* Wrist: x[i+1] = x[i] + v(i) / RATE with v rising linearly to frame 258 and falling
     * faster after it, so the central-difference speed (v(i) + v(i-1)) / 2 peaks at 258. */
    double x = 0.0;
    for (size_t i = 0; i < N; i++) {
        double v = i <= 258 ? 0.1 * (double)i : 0.1 * 258.0 - 0.15 * ((double)i - 258.0);
        if (v < 0.0)
            v = 0.0;
        t->wrist[3 * i] = x;
        t->wrist[3 * i + 1] = 0.0;
        t->wrist[3 * i + 2] = 0.0;
        x += v / RATE;
    }
    t->in.n_frames = N;
    t->in.rate_hz = RATE;
    t->in.plate_fz = t->fz;
    t->in.n_analog = N * APF;
    t->in.analog_per_frame = APF;
    t->in.lead_heel = t->heel;
    t->in.lead_toe = t->toe;
    t->in.gh_axial = t->gh;
    t->in.ball1 = t->ball1;
    t->in.ball2 = t->ball2;
    t->in.hand_end = t->hand;
    t->in.wrist = t->wrist;
    t->p.fc_force_threshold_n = 20.0;
    t->p.fc_foot_speed_threshold_mps = 0.2;
    t->p.mer_window_s = 0.8;
    t->p.br_baseline_frames = 20;
    t->p.br_distance_threshold_m = 0.05;
    t->p.br_wrist_lag_s = 0.02;
    t->p.mir_window_s = 0.1;
    t->p.max_iterations = 5;
    return t;
}

static void expect_event(const kin_events_set *s, kin_events_id id, size_t frame,
                         kin_events_method m)
{
    assert_int_equal(s->ev[id].found, 1);
    assert_int_equal(s->ev[id].frame, frame);
    assert_int_equal(s->ev[id].method, m);
    KT_NEAR(s->ev[id].time_s, (double)frame / RATE, 1e-15);
}

static void test_names(void **state)
{
    (void)state;
    const char *unknown = kin_events_strerror(KIN_EVENTS_ECOUNT);
    assert_string_equal(unknown, kin_events_strerror(-1));
    for (int c = 0; c < KIN_EVENTS_ECOUNT; c++) {
        assert_true(strcmp(kin_events_strerror(c), unknown) != 0);
        for (int d = 0; d < c; d++)
            assert_true(strcmp(kin_events_strerror(c), kin_events_strerror(d)) != 0);
    }
    assert_string_equal(kin_events_name(KIN_EVENTS_FC), "FC");
    assert_string_equal(kin_events_name(KIN_EVENTS_MER), "MER");
    assert_string_equal(kin_events_name(KIN_EVENTS_BR), "BR");
    assert_string_equal(kin_events_name(KIN_EVENTS_MIR), "MIR");
    assert_null(kin_events_name(KIN_EVENTS_N));
    const char *want[] = {"none", "force_plate", "c3d_event", "marker_speed", "ball_markers",
                          "wrist_speed_lag", "angle_extremum", "force_plate_10pct_bw",
                          "force_plate_100pct_bw", "knee_marker_height", "ankle_marker_height"};
    for (int m = 0; m < KIN_EVENTS_EVM_COUNT; m++)
        assert_string_equal(kin_events_method_name((kin_events_method)m), want[m]);
    assert_null(kin_events_method_name(KIN_EVENTS_EVM_COUNT));
    assert_string_equal(kin_events_foot_event_name(KIN_EVENTS_FOOT_FP10), "FP10");
    assert_string_equal(kin_events_foot_event_name(KIN_EVENTS_FOOT_FP100), "FP100");
    assert_string_equal(kin_events_foot_event_name(KIN_EVENTS_FOOT_PKH), "PKH");
    assert_null(kin_events_foot_event_name(KIN_EVENTS_FOOT_N));
}

/* Plate FC, ball-marker BR, angle extrema: all at the constructed frames; MER settles on the
 * first pass because the provisional window's minimum lies before BR. */
static void test_full_trial(void **state)
{
    (void)state;
    trial *t = make_trial();
    kin_events_set s;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_FC, F_FC, KIN_EVENTS_EVM_FORCE_PLATE);
    expect_event(&s, KIN_EVENTS_MER, F_MER, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    expect_event(&s, KIN_EVENTS_BR, F_BR, KIN_EVENTS_EVM_BALL_MARKERS);
    expect_event(&s, KIN_EVENTS_MIR, F_MIR, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    assert_int_equal(s.iterations, 1);
    for (int e = 0; e < KIN_EVENTS_N; e++)
        assert_int_equal(s.ev[e].estimated, 0);
    /* One ball marker missing throughout: the other alone is the centroid's stand-in, and
     * it sits 2 cm off the centroid, far below the 5 cm threshold's effect on the frame. */
    t->in.ball2 = NULL;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_BR, F_BR, KIN_EVENTS_EVM_BALL_MARKERS);
    free(t);
}

/* The analog sample -> frame rule: sample k is frame floor(k / APF), at both ends of a
 * frame. */
static void test_plate_sample_rule(void **state)
{
    (void)state;
    trial *t = make_trial();
    const size_t ks[] = {1230, 1239, 1240};
    for (size_t j = 0; j < 3; j++) {
        for (size_t k = 0; k < N * APF; k++)
            t->fz[k] = k < ks[j] ? 19.99 : 20.01; /* threshold 20 N is exceeded, not met */
        kin_events_set s;
        assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
        assert_int_equal(s.ev[KIN_EVENTS_FC].frame, ks[j] / APF);
    }
    free(t);
}

/* A deeper external rotation after release (follow-through) misleads the provisional MER;
 * the iteration recovers the true MER and BR in two passes, and one pass is not enough. */
static void test_iteration(void **state)
{
    (void)state;
    trial *t = make_trial();
    t->gh[350] = -4.0; /* provisional MER 350 -> BR 340 -> MER 250 -> BR 262 -> MER 250 */
    t->p.mer_window_s = 1.5; /* the provisional window reaches the decoy */
    kin_events_set s;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_MER, F_MER, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    expect_event(&s, KIN_EVENTS_BR, F_BR, KIN_EVENTS_EVM_BALL_MARKERS);
    assert_int_equal(s.iterations, 2);
    t->p.mer_window_s = 1e300; /* clipped to the trial, no overflow */
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_MER, F_MER, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    assert_int_equal(s.iterations, 2);
    t->p.max_iterations = 1;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_ENOTCONV);
    assert_int_equal(s.ev[KIN_EVENTS_FC].found, 1);
    assert_int_equal(s.ev[KIN_EVENTS_MER].found, 0);
    assert_int_equal(s.ev[KIN_EVENTS_BR].found, 0);
    free(t);
}

/* A lead-side C3D foot contact wins over the plate; without ball markers a C3D release is
 * used; MER is then the minimum over FC..BR. */
static void test_c3d_events_win(void **state)
{
    (void)state;
    trial *t = make_trial();
    t->in.has_c3d_foot_contact = 1;
    t->in.c3d_foot_contact_frame = 131;
    t->in.ball1 = t->in.ball2 = NULL;
    t->in.has_c3d_release = 1;
    t->in.c3d_release_frame = 245; /* before the angle minimum: MER is then BR's frame */
    kin_events_set s;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_FC, 131, KIN_EVENTS_EVM_C3D_EVENT);
    expect_event(&s, KIN_EVENTS_BR, 245, KIN_EVENTS_EVM_C3D_EVENT);
    expect_event(&s, KIN_EVENTS_MER, 245, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    assert_int_equal(s.iterations, 0);
    t->in.c3d_release_frame = 130; /* before the C3D foot contact */
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EORDER);
    assert_int_equal(s.ev[KIN_EVENTS_MER].found, 0);
    t->in.c3d_release_frame = F_BR;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_MER, F_MER, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    expect_event(&s, KIN_EVENTS_MIR, F_MIR, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    free(t);
}

/* Without plate or C3D event: FC from the foot markers (the still apex is skipped). */
static void test_marker_speed_fc(void **state)
{
    (void)state;
    trial *t = make_trial();
    t->in.plate_fz = NULL;
    kin_events_set s;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_FC, 123, KIN_EVENTS_EVM_MARKER_SPEED);
    t->in.lead_toe = NULL; /* heel alone */
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_FC, 123, KIN_EVENTS_EVM_MARKER_SPEED);
    /* A foot that never stops after the lift. */
    for (size_t i = 96; i < N; i++)
        t->heel[3 * i] = 0.01 * (double)i;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EFC);
    assert_int_equal(s.ev[KIN_EVENTS_FC].found, 0);
    /* No valid foot frame at all. */
    for (size_t i = 0; i < N; i++)
        t->heel[3 * i + 2] = NAN;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EFC);
    free(t);
}

/* Without ball markers or C3D release: peak wrist speed (frame 258 by construction: the
 * central difference peaks where the increments do) plus 4 frames of lag, flagged. */
static void test_wrist_speed_lag(void **state)
{
    (void)state;
    trial *t = make_trial();
    t->in.ball1 = t->in.ball2 = NULL;
    kin_events_set s;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    /* speed(i) = (x[i+1]-x[i-1]) rate/2 = (v(i) + v(i-1))/2: largest at i = 258 */
    expect_event(&s, KIN_EVENTS_BR, 258 + 4, KIN_EVENTS_EVM_WRIST_SPEED_LAG);
    assert_int_equal(s.ev[KIN_EVENTS_BR].estimated, 1);
    expect_event(&s, KIN_EVENTS_MER, F_MER, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    t->p.br_wrist_lag_s = 1.0; /* beyond the trial */
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EBR);
    t->in.wrist = NULL;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_ENOBRSRC);
    assert_int_equal(s.ev[KIN_EVENTS_FC].found, 1);
    free(t);
}

static void test_missing_inputs(void **state)
{
    (void)state;
    trial *t = make_trial();
    kin_events_set s;
    assert_int_equal(kin_events_find(NULL, &t->p, &s), KIN_EVENTS_EINVAL);
    assert_int_equal(kin_events_find(&t->in, NULL, &s), KIN_EVENTS_EINVAL);
    assert_int_equal(kin_events_find(&t->in, &t->p, NULL), KIN_EVENTS_EINVAL);
    kin_events_input in = t->in;
    in.n_frames = 0;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EINVAL);
    in = t->in;
    in.rate_hz = -200.0;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EINVAL);
    in = t->in;
    in.hand_end = NULL;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EINVAL);
    in = t->in;
    in.analog_per_frame = 0;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_ESIZE);
    in = t->in;
    in.has_c3d_foot_contact = 1;
    in.c3d_foot_contact_frame = N;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_ESIZE);
    in = t->in;
    in.ball1 = in.ball2 = NULL;
    in.has_c3d_release = 1;
    in.c3d_release_frame = N + 3;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_ESIZE);
    in = t->in;
    in.plate_fz = NULL;
    in.lead_heel = in.lead_toe = NULL;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_ENOFCSRC);
    assert_int_equal(s.ev[KIN_EVENTS_FC].found, 0);
    in = t->in;
    in.n_analog = K_FC; /* the plate never reaches the threshold */
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EFC);
    in = t->in;
    in.analog_per_frame = 1; /* the sample above threshold maps past the last frame */
    in.plate_fz = t->fz + K_FC - N - 5;
    in.n_analog = N + 10;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EFC);
    in = t->in;
    in.gh_axial = NULL;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_ENOGH);
    expect_event(&s, KIN_EVENTS_FC, F_FC, KIN_EVENTS_EVM_FORCE_PLATE);
    free(t);
}

static void test_bad_params(void **state)
{
    (void)state;
    trial *t = make_trial();
    kin_events_set s;
    for (int k = 0; k < 10; k++) {
        kin_events_params p = t->p;
        switch (k) {
        case 0: p.fc_force_threshold_n = 0.0; break;
        case 1: p.fc_foot_speed_threshold_mps = NAN; break;
        case 2: p.mer_window_s = -0.1; break;
        case 3: p.br_baseline_frames = 0; break;
        case 4: p.br_distance_threshold_m = 0.0; break;
        case 5: p.br_wrist_lag_s = -0.01; break;
        case 6: p.mir_window_s = INFINITY; break;
        case 7: p.max_iterations = 0; break;
        case 8: p.br_baseline_frames = KIN_EVENTS_MAX_BASELINE + 1; break;
        default: p.fc_force_threshold_n = -20.0; break;
        }
        assert_int_equal(kin_events_find(&t->in, &p, &s), KIN_EVENTS_EPARAM);
    }
    free(t);
}

/* The angle and ball-marker failure statuses. */
static void test_angle_and_ball_failures(void **state)
{
    (void)state;
    trial *t = make_trial();
    kin_events_set s;
    /* No valid angle from FC on. */
    double saved[N];
    memcpy(saved, t->gh, sizeof saved);
    for (size_t i = F_FC; i < N; i++)
        t->gh[i] = NAN;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EMER);
    memcpy(t->gh, saved, sizeof saved);
    /* Baseline: longer than the trial; then MER too close to the start for it. */
    t->p.br_baseline_frames = N;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EBRBASE);
    t->p.br_baseline_frames = 20;
    kin_events_input in = t->in;
    in.has_c3d_foot_contact = 1;
    in.c3d_foot_contact_frame = 2;
    for (size_t i = 0; i < 40; i++)
        t->gh[i] = -2.9 + 0.01 * fabs((double)i - 10.0); /* minimum at frame 10 */
    t->p.mer_window_s = 0.1;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EBRBASE);
    memcpy(t->gh, saved, sizeof saved);
    t->p.mer_window_s = 0.8;
    /* Baseline with fewer than half its frames valid. */
    for (size_t i = F_MER - 20; i < F_MER - 9; i++)
        t->hand[3 * i] = NAN;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EBRBASE);
    for (size_t i = F_MER - 20; i < F_MER - 9; i++)
        t->hand[3 * i] = 0.5 + 0.01 * (double)i;
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_OK);
    /* A ball-marker glitch in the baseline window before a late FC: BR would precede FC. */
    in = t->in;
    in.has_c3d_foot_contact = 1;
    in.c3d_foot_contact_frame = 240;
    double keep = t->ball1[3 * 232];
    t->ball1[3 * 232] += 0.5;
    t->ball2[3 * 232] += 0.5;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EORDER);
    t->ball1[3 * 232] = t->ball2[3 * 232] = keep;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_BR, F_BR, KIN_EVENTS_EVM_BALL_MARKERS);
    /* The ball never leaves the hand. */
    for (size_t i = 0; i < N; i++) {
        t->ball1[3 * i] = t->hand[3 * i] + 0.03;
        t->ball2[3 * i] = t->hand[3 * i] + 0.03;
    }
    assert_int_equal(kin_events_find(&t->in, &t->p, &s), KIN_EVENTS_EBR);
    assert_int_equal(s.ev[KIN_EVENTS_BR].found, 0);
    free(t);
}

/* MIR: the window is clipped at the trial's end; a maximum on that edge is refused, one
 * inside is accepted; BR on the last frame leaves no window. */
static void test_mir_window(void **state)
{
    (void)state;
    trial *t = make_trial();
    t->in.ball1 = t->in.ball2 = NULL;
    t->in.has_c3d_release = 1;
    kin_events_set s;
    kin_events_input in = t->in;
    in.n_frames = F_BR + 10; /* window 263..272 clipped; angle still rising at 271 */
    in.c3d_release_frame = F_BR;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EMIR);
    expect_event(&s, KIN_EVENTS_MER, F_MER, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    assert_int_equal(s.ev[KIN_EVENTS_MIR].found, 0);
    in.n_frames = F_MIR + 5; /* clipped, but the maximum at 275 lies inside */
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_OK);
    expect_event(&s, KIN_EVENTS_MIR, F_MIR, KIN_EVENTS_EVM_ANGLE_EXTREMUM);
    in.n_frames = N;
    in.c3d_release_frame = N - 1;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EMIR);
    in.c3d_release_frame = F_BR;
    for (size_t i = F_BR + 1; i <= F_BR + 20; i++)
        t->gh[i] = NAN;
    assert_int_equal(kin_events_find(&in, &t->p, &s), KIN_EVENTS_EMIR);
    free(t);
}

static void test_c3d_labels(void **state)
{
    (void)state;
    kin_events_c3d_label_kind k;
    assert_int_equal(kin_events_c3d_label(NULL, "Left", "Left", &k), KIN_EVENTS_EINVAL);
    assert_int_equal(kin_events_c3d_label("Foot Strike", "Left", NULL, &k), KIN_EVENTS_EINVAL);
    assert_int_equal(kin_events_c3d_label("Foot Strike", "Left", "Left", NULL), KIN_EVENTS_EINVAL);
    struct {
        const char *label, *context, *lead;
        kin_events_c3d_label_kind want;
    } cases[] = {
        {"Foot Strike", "Left", "Left", KIN_EVENTS_C3D_LABEL_FOOT_CONTACT},
        {"foot strike", "LEFT", "Left", KIN_EVENTS_C3D_LABEL_FOOT_CONTACT},
        {"Foot Strike", "Right", "Left", KIN_EVENTS_C3D_LABEL_OTHER},
        {"Foot Off", "Left", "Left", KIN_EVENTS_C3D_LABEL_OTHER},
        {"Foot_Contact", "Right", "Right", KIN_EVENTS_C3D_LABEL_FOOT_CONTACT},
        {"Left Foot Contact", "General", "Left", KIN_EVENTS_C3D_LABEL_FOOT_CONTACT},
        {"Left Foot Contact", NULL, "Left", KIN_EVENTS_C3D_LABEL_FOOT_CONTACT},
        {"Right Foot Contact", "", "Left", KIN_EVENTS_C3D_LABEL_OTHER},
        {"FS", "Left", "Left", KIN_EVENTS_C3D_LABEL_FOOT_CONTACT},
        {"FSX", "Left", "Left", KIN_EVENTS_C3D_LABEL_OTHER},
        {"Ball Release", "General", "Left", KIN_EVENTS_C3D_LABEL_RELEASE},
        {"RELEASE", "Right", "Left", KIN_EVENTS_C3D_LABEL_RELEASE},
        {"Event", "Left", "Left", KIN_EVENTS_C3D_LABEL_OTHER},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        k = (kin_events_c3d_label_kind)99;
        assert_int_equal(kin_events_c3d_label(cases[i].label, cases[i].context, cases[i].lead, &k),
                         KIN_EVENTS_OK);
        if (k != cases[i].want)
            fail_msg("label '%s' context '%s': kind %d, expected %d", cases[i].label,
                     cases[i].context ? cases[i].context : "(null)", (int)k, (int)cases[i].want);
    }
}

/* OBP's foot events against closed forms.  The lead plate loads as
 * |Fz|(t) = A (1 - exp(-(t - t0) / tau)) from t0 (negative z up, as many plates), so the
 * force first reaches a fraction c of body weight W at t_c = t0 - tau ln(1 - c W / A): the
 * first sample at or after it is ceil(t_c fa), in point frame floor(sample / 4).  The knee
 * rises and falls as h0 + a exp(-((t - tp) / s)^2), whose highest sample is the frame
 * nearest tp. */
static void test_foot_events(void **state)
{
    (void)state;
    enum { FNF = 200, FAPF = 4 };
    const double rate = 250.0, fa = rate * FAPF, W = 853.7, A = 1.93 * 853.7, t0 = 0.4113, tau = 0.0371;
    static double fz[FNF * FAPF], knee[3 * FNF], ankle[3 * FNF];
    for (size_t k = 0; k < FNF * FAPF; k++) {
        double t = (double)k / fa;
        fz[k] = t < t0 ? -1.7 : -A * (1.0 - exp(-(t - t0) / tau));
    }
    const double tp = 0.1234, h0 = 0.51, a = 0.33, sd = 0.061;
    for (size_t i = 0; i < FNF; i++) {
        double t = (double)i / rate;
        knee[3 * i] = 0.2 + 0.9 * t;
        knee[3 * i + 1] = 0.25;
        knee[3 * i + 2] = h0 + a * exp(-((t - tp) / sd) * ((t - tp) / sd));
        ankle[3 * i] = knee[3 * i];
        ankle[3 * i + 1] = knee[3 * i + 1];
        ankle[3 * i + 2] = knee[3 * i + 2] - 0.45;
    }
    double t10 = t0 - tau * log(1.0 - 0.10 * W / A), t100 = t0 - tau * log(1.0 - W / A);
    size_t f10 = (size_t)ceil(t10 * fa) / FAPF, f100 = (size_t)ceil(t100 * fa) / FAPF;
    size_t fpk = (size_t)lround(tp * rate);
    assert_true(f10 < f100 && f100 < FNF && fpk == 31);
    kin_events_foot_input in = {.n_frames = FNF, .rate_hz = rate, .plate_fz = fz, .n_analog = FNF * FAPF,
                         .analog_per_frame = FAPF, .body_weight_n = W, .lead_knee = knee,
                         .lead_ankle = ankle, .pkh_last_frame = f10};
    kin_events_foot_set fs;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_OK);
    assert_true(fs.ev[KIN_EVENTS_FOOT_FP10].found && fs.ev[KIN_EVENTS_FOOT_FP100].found && fs.ev[KIN_EVENTS_FOOT_PKH].found);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_FP10].frame, f10);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_FP100].frame, f100);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_PKH].frame, fpk);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_FP10].method, KIN_EVENTS_EVM_PLATE_10PCT_BW);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_FP100].method, KIN_EVENTS_EVM_PLATE_100PCT_BW);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_PKH].method, KIN_EVENTS_EVM_KNEE_HEIGHT);
    assert_true(fabs(fs.ev[KIN_EVENTS_FOOT_FP100].time_s - (double)f100 / rate) < 1e-15);
    /* Without a knee marker the ankle gives the same peak. */
    in.lead_knee = NULL;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_OK);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_PKH].frame, fpk);
    assert_int_equal(fs.ev[KIN_EVENTS_FOOT_PKH].method, KIN_EVENTS_EVM_ANKLE_HEIGHT);
    /* A window ending while the knee still rises (or a trial starting after the peak) has
     * no peak; missing frames at the window's end do not make one. */
    in.lead_knee = knee;
    in.pkh_last_frame = 20;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_OK);
    assert_false(fs.ev[KIN_EVENTS_FOOT_PKH].found);
    in.pkh_last_frame = f10;
    for (size_t i = 0; i < 40; i++)
        knee[3 * i + 2] = NAN;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_OK);
    assert_false(fs.ev[KIN_EVENTS_FOOT_PKH].found);
    in.lead_knee = NULL;
    in.lead_ankle = NULL;
    /* A pitcher heavier than the plate's peak: FP10 without FP100; no body weight: neither. */
    in.body_weight_n = 1.2 * A;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_OK);
    assert_true(fs.ev[KIN_EVENTS_FOOT_FP10].found);
    assert_false(fs.ev[KIN_EVENTS_FOOT_FP100].found);
    assert_false(fs.ev[KIN_EVENTS_FOOT_PKH].found);
    in.body_weight_n = NAN;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_OK);
    assert_false(fs.ev[KIN_EVENTS_FOOT_FP10].found || fs.ev[KIN_EVENTS_FOOT_FP100].found);
    /* Bad input. */
    in.body_weight_n = W;
    in.analog_per_frame = 0;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_ESIZE);
    in.analog_per_frame = FAPF;
    in.rate_hz = 0;
    assert_int_equal(kin_events_foot_events_find(&in, &fs), KIN_EVENTS_EINVAL);
    assert_int_equal(kin_events_foot_events_find(NULL, &fs), KIN_EVENTS_EINVAL);
    in.rate_hz = rate;
    assert_int_equal(kin_events_foot_events_find(&in, NULL), KIN_EVENTS_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_full_trial),
        cmocka_unit_test(test_plate_sample_rule),
        cmocka_unit_test(test_iteration),
        cmocka_unit_test(test_c3d_events_win),
        cmocka_unit_test(test_marker_speed_fc),
        cmocka_unit_test(test_wrist_speed_lag),
        cmocka_unit_test(test_missing_inputs),
        cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_angle_and_ball_failures),
        cmocka_unit_test(test_mir_window),
        cmocka_unit_test(test_c3d_labels),
        cmocka_unit_test(test_foot_events),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
