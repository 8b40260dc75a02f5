/* test_dyn_trial.c - the dynamics of one trial on plain arrays (src/dyn/trial.h), without
 * SQLite:
 *   - a static arm abducted 90 deg: the GH abduction moment is the closed form of the
 *     weights and their moment arms, the shoulder force the distal weight, both models;
 *   - the synthetic cohort's pitch (src/synth ground truth: angles and their rates): the
 *     Lagrangian and Newton-Euler engines agree to 1e-9 on every frame, the cycle starts at
 *     FC, the ball changes the moments only while it is held;
 *   - both models at once (dyn_trial_compute_pair) equal to each computed alone, to the bit,
 *     with and without the ball and with a moving GHJC;
 *   - the GHJC path: a point fixed in the moving trunk comes back as that point with rates 0;
 *   - the heading frame of a session throwing along +Y;
 *   - a trial without a body mass fails saying so. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/trial.h"
#include "kin_testutil.h"
#include "synth/synth.h"

#define NQ DYN_TRIAL_NQ
#define G 9.81

/* The defaults of model_param (002_model_param.sql), Clauser's fractions. */
static dyn_trial_params params(void)
{
    dyn_trial_params p;
    memset(&p, 0, sizeof p);
    p.gravity = G;
    const double frac[4] = {0.5070, 0.0263, 0.0161, 0.0065};
    memcpy(p.frac, frac, sizeof frac);
    p.ball_mass = 0.145;
    p.law_in = (dyn_muscle_default_in){0, 0, 35, 0.5, 0.1, 10, 0.25, 1.8, 0.17};
    const double pcsa[5] = {8.2, 40.0, 25.0, 15.9, 11.9}, rest[5] = {0.270, 0.270, 0.181, 0.202, 0.140};
    memcpy(p.pcsa, pcsa, sizeof pcsa);
    memcpy(p.rest, rest, sizeof rest);
    p.rest_ref = 0.30;
    p.bi_z = -0.02;
    p.tri_z = 0.02;
    p.delt_y = -0.01;
    p.delt_z = -0.45;
    p.pec_x = 0.01;
    p.pec_z = -0.15;
    const double io[3] = {-0.01, 0.08, -0.05}, ii[2] = {-0.018, -0.018};
    memcpy(p.infra_o, io, sizeof io);
    memcpy(p.infra_i, ii, sizeof ii);
    p.cycle_points = 101;
    return p;
}

static const double Ls[8] = {0.4461, 0.1693, 0.0452, 0.3117, 0.2691, 0.0347, 0.1893, 0.0347};

/* An input with the trunk-frame landmarks of a right arm and identity heading. */
static dyn_trial_input input_base(size_t n)
{
    dyn_trial_input in;
    memset(&in, 0, sizeof in);
    in.n = n;
    in.rate = 250;
    const double H[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(in.H, H, sizeof H);
    memcpy(in.L, Ls, sizeof Ls);
    in.mass = 84.37;
    in.elbow_width = in.wrist_width = NAN;
    const double gh[3] = {0.0213, -0.1874, 0.4461}, rsac[3] = {-0.0112, -0.1955, 0.4893}, clav[3] = {0.1, 0, 0.2},
                 rsaa[3] = {-0.0396, -0.1768, 0.4905};
    memcpy(in.ghjc, gh, sizeof gh);
    memcpy(in.rsac, rsac, sizeof rsac);
    memcpy(in.clav, clav, sizeof clav);
    memcpy(in.rsaa, rsaa, sizeof rsaa);
    in.fp100 = -1;
    return in;
}

static void test_static_closed_form(void **state)
{
    (void)state;
    enum { N = 12 };
    double q[N * NQ] = {0}, qd[N * NQ] = {0}, qdd[N * NQ] = {0};
    unsigned char valid[N];
    for (size_t i = 0; i < N; i++) {
        q[i * NQ + 0] = 0.5;
        q[i * NQ + 1] = 0.2;
        q[i * NQ + 2] = 1.1;
        q[i * NQ + 6] = M_PI / 2;
        valid[i] = 1;
    }
    dyn_trial_input in = input_base(N);
    in.q = q;
    in.qd = qd;
    in.qdd = qdd;
    in.valid = valid;
    dyn_trial_params p = params();
    p.ball_on[DYN_TRIAL_NEWTON] = 1; /* on, but a static trial has no ball */
    const double M = in.mass, mu = 0.0263 * M, mf = 0.0161 * M, mh = 0.0065 * M;
    const double abd = G * (mu * Ls[3] / 2 + mf * (Ls[3] + Ls[4] / 2) + mh * (Ls[3] + Ls[4] + Ls[6] / 2));
    const double w = G * (mu + mf + mh);
    for (int model = 0; model < 2; model++) {
        dyn_trial_result r;
        int rc = dyn_trial_compute(&p, &in, model, &r);
        if (rc)
            print_error("%s\n", r.reason);
        assert_int_equal(rc, 0);
        assert_int_equal(r.frames_null, 0);
        assert_null(r.cyc); /* no events */
        assert_string_equal(r.ball_note, model ? "not a pitching trial: no ball" : "ball_mass_lagrange = 0");
        for (size_t i = 0; i < N; i++) {
            KT_NEAR(r.net[i * NQ + 6], abd, 1e-9 * abd);
            const double *F = &r.loads[i * DYN_LOADS_NVAL + DYN_LOADS_SHOULDER * DYN_LOADS_NCOMP];
            KT_NEAR(sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]), w, 1e-9 * w);
        }
        assert_true(r.check <= 1e-9);
        dyn_trial_result_free(&r);
    }
}

/* The synthetic cohort's fastball of one pitcher (src/synth ground truth: angles and their
 * rates, accelerations by central differences of the rates) as a trial's input, every frame
 * valid, with its events.  Free with pitch_free. */
typedef struct pitch_fixture {
    synth_cohort *c;
    synth_trial *t;
    double *qdd;
    unsigned char *valid;
    size_t n;
    const synth_events *ev;
    dyn_trial_input in;
} pitch_fixture;

static void pitch_make(pitch_fixture *f)
{
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 1;
    o.type_mask = 1u << SYNTH_FF;
    o.pitches = 1;
    o.noise_m = 0;
    o.gap_probability = 0;
    o.left_fraction = 0;
    synth_error e;
    memset(f, 0, sizeof *f);
    assert_int_equal(synth_cohort_alloc(&o, &f->c, &e), 0);
    assert_int_equal(synth_trial_pitch(f->c, 0, SYNTH_FF, 1, &f->t, &e), 0);
    const size_t n = f->n = synth_trial_nframes(f->t);
    const double *tq = synth_trial_q(f->t), *tqd = synth_trial_qdot(f->t);
    const double h = 1.0 / synth_trial_rate(f->t);
    f->qdd = calloc(n * NQ, sizeof *f->qdd);
    f->valid = malloc(n);
    assert_true(f->qdd && f->valid);
    for (size_t i = 0; i < n; i++) {
        size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
        for (size_t k = 0; k < NQ; k++)
            f->qdd[i * NQ + k] = (tqd[b * SYNTH_NQ + k] - tqd[a * SYNTH_NQ + k]) / ((double)(b - a) * h);
        f->valid[i] = 1;
    }
    const synth_segments *seg = synth_trial_segments(f->t);
    const synth_events *ev = f->ev = synth_trial_events(f->t);
    dyn_trial_input *in = &f->in;
    *in = input_base(n);
    in->rate = synth_trial_rate(f->t);
    in->q = tq;
    in->qd = tqd;
    in->qdd = f->qdd;
    in->valid = f->valid;
    memcpy(in->L, seg->L, sizeof in->L);
    memcpy(in->ghjc, seg->ghjc_trunk, sizeof in->ghjc);
    in->mass = synth_cohort_pitcher(f->c, 0)->mass_kg;
    in->is_pitch = 1;
    in->have_events = 1;
    const size_t evf[4] = {ev->fc, ev->mer, ev->br, ev->mir};
    for (int k = 0; k < 4; k++) {
        in->ev_frame[k] = evf[k];
        in->ev_pct[k] = 100.0 * (double)(evf[k] - ev->fc) / (double)(ev->mir - ev->fc);
    }
}

static void pitch_free(pitch_fixture *f)
{
    free(f->qdd);
    free(f->valid);
    synth_trial_free(f->t);
    synth_cohort_free(f->c);
}

static void test_pitch_engines_agree(void **state)
{
    (void)state;
    pitch_fixture f;
    pitch_make(&f);
    const size_t n = f.n;
    const synth_events *ev = f.ev;
    dyn_trial_input in = f.in;
    dyn_trial_params p = params();
    dyn_trial_result r[2], rb;
    for (int model = 0; model < 2; model++) {
        int rc = dyn_trial_compute(&p, &in, model, &r[model]);
        if (rc)
            print_error("%s\n", r[model].reason);
        assert_int_equal(rc, 0);
        assert_true(r[model].check <= 1e-9);
        assert_non_null(r[model].cyc);
        assert_non_null(r[model].cyc_load);
        /* The cycle's first point is FC's frame, its last MIR's (GH abduction, net). */
        KT_NEAR(r[model].cyc[0], r[model].net[ev->fc * NQ + DYN_MODEL_ARM_GH_ABD], 1e-12 * fabs(r[model].cyc[0]));
        KT_NEAR(r[model].ev[3][0], r[model].net[ev->mir * NQ + DYN_MODEL_ARM_GH_ABD], 0.0);
        assert_true(r[model].start_frame == (long long)ev->fc);
    }
    /* Without the ball the two models' net moments are the two engines' own. */
    double big = 0;
    for (size_t i = 0; i < n * NQ; i++)
        big = fmax(big, fabs(r[0].net[i]));
    for (size_t i = 0; i < n * NQ; i++)
        KT_NEAR(r[1].net[i], r[0].net[i], 1e-9 * big);
    /* The ball (Newtonian model): held until BR, then the hand is empty. */
    p.ball_on[DYN_TRIAL_NEWTON] = 1;
    assert_int_equal(dyn_trial_compute(&p, &in, DYN_TRIAL_NEWTON, &rb), 0);
    assert_true(rb.ball);
    assert_int_equal(rb.ball_release, (long long)ev->br);
    double before = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 3; k < NQ; k++) {
            double d = fabs(rb.net[i * NQ + k] - r[1].net[i * NQ + k]);
            if (i >= ev->br)
                KT_NEAR(d, 0.0, 1e-12 * big);
            else
                before = fmax(before, d);
        }
    assert_true(before > 1.0); /* N m: a 0.145 kg ball at arm's length */
    dyn_trial_result_free(&rb);
    dyn_trial_result_free(&r[0]);
    dyn_trial_result_free(&r[1]);
    /* No body mass. */
    in.mass = 0;
    assert_int_equal(dyn_trial_compute(&p, &in, DYN_TRIAL_LAGRANGE, &rb), -1);
    assert_string_equal(rb.reason, "no body mass");
    dyn_trial_result_free(&rb);
    dyn_trial_result_free(NULL);
    assert_string_equal(dyn_trial_model_name(DYN_TRIAL_NEWTON), "newton");
    assert_null(dyn_trial_model_name(2));
    pitch_free(&f);
}

/* Every output of two results of n frames the same to the bit. */
static void assert_same_result(const dyn_trial_result *a, const dyn_trial_result *b, size_t n, size_t np)
{
    assert_int_equal(a->failed, b->failed);
    assert_string_equal(a->reason, b->reason);
    assert_int_equal(a->ball, b->ball);
    assert_true(a->ball_release == b->ball_release);
    assert_string_equal(a->ball_note, b->ball_note);
    assert_string_equal(a->radii_source, b->radii_source);
    assert_int_equal(a->frames_null, b->frames_null);
    assert_string_equal(a->null_reason, b->null_reason);
    assert_memory_equal(&a->check, &b->check, sizeof a->check);
    assert_memory_equal(a->spans, b->spans, sizeof a->spans);
    const double *pa[] = {a->net, a->drive, a->mq, a->len, a->vel, a->force, a->loads, a->power, a->cyc, a->cyc_load};
    const double *pb[] = {b->net, b->drive, b->mq, b->len, b->vel, b->force, b->loads, b->power, b->cyc, b->cyc_load};
    const size_t len[] = {n * NQ, n * NQ, DYN_TRIAL_NM * n * NQ, n * DYN_TRIAL_NM, n * DYN_TRIAL_NM, n * DYN_TRIAL_NM,
                          n * DYN_LOADS_NVAL, n * DYN_LOADS_NPOWER, np * DYN_TRIAL_NCYCCOL, np * DYN_LOADS_NVAL};
    for (size_t k = 0; k < sizeof len / sizeof len[0]; k++) {
        assert_true((pa[k] == NULL) == (pb[k] == NULL));
        if (pa[k])
            assert_memory_equal(pa[k], pb[k], len[k] * sizeof(double));
    }
    assert_memory_equal(a->ev, b->ev, sizeof a->ev);
    assert_memory_equal(a->ev_load, b->ev_load, sizeof a->ev_load);
    assert_memory_equal(a->peak, b->peak, sizeof a->peak);
    assert_true(a->start_frame == b->start_frame);
    assert_true((a->start_event == NULL) == (b->start_event == NULL));
    if (a->start_event)
        assert_string_equal(a->start_event, b->start_event);
    assert_memory_equal(a->energy, b->energy, sizeof a->energy);
    assert_memory_equal(&a->arm_slot, &b->arm_slot, sizeof a->arm_slot);
    assert_int_equal(a->energy_skipped, b->energy_skipped);
}

/* The synthetic pitch as test_pitch_engines_agree builds it, computed by dyn_trial_compute_pair
 * and by dyn_trial_compute per model: the same results, with the ball off and on, with a GHJC
 * path that moves in the trunk, and for a trial whose first frames have no kinematics. */
static void test_pair_equals_single(void **state)
{
    (void)state;
    pitch_fixture f;
    pitch_make(&f);
    const size_t n = f.n;
    double *gp = malloc(n * 3 * sizeof *gp), *gv = malloc(n * 3 * sizeof *gv), *ga = malloc(n * 3 * sizeof *ga);
    assert_true(gp && gv && ga);
    const double h = 1.0 / f.in.rate, *g0 = f.in.ghjc;
    for (size_t i = 0; i < n; i++) {
        f.valid[i] = i >= 3; /* three frames without kinematics */
        const double w = 2 * M_PI * 2.0, s = sin(w * (double)i * h), cs = cos(w * (double)i * h);
        for (size_t k = 0; k < 3; k++) {
            const double amp = 0.004 * (double)(k + 1);
            gp[3 * i + k] = g0[k] + amp * s;
            gv[3 * i + k] = amp * w * cs;
            ga[3 * i + k] = -amp * w * w * s;
        }
    }
    dyn_trial_input in = f.in;
    dyn_trial_params p = params();
    for (int variant = 0; variant < 4; variant++) {
        p.ball_on[DYN_TRIAL_NEWTON] = variant & 1;
        p.ball_on[DYN_TRIAL_LAGRANGE] = variant == 3; /* both models carrying the ball */
        in.gpath = variant >= 2 ? gp : NULL;
        in.gvel = variant >= 2 ? gv : NULL;
        in.gacc = variant >= 2 ? ga : NULL;
        dyn_trial_result one[2], two[2];
        for (int model = 0; model < 2; model++)
            assert_int_equal(dyn_trial_compute(&p, &in, model, &one[model]), 0);
        assert_int_equal(dyn_trial_compute_pair(&p, &in, two), 0);
        for (int model = 0; model < 2; model++) {
            assert_int_equal(two[model].frames_null, 3);
            assert_same_result(&two[model], &one[model], n, p.cycle_points);
        }
        assert_int_equal(two[DYN_TRIAL_NEWTON].ball, variant & 1);
        dyn_trial_result_free(&one[0]);
        dyn_trial_result_free(&one[1]);
        dyn_trial_result_free(&two[0]);
        dyn_trial_result_free(&two[1]);
    }
    /* A trial that cannot build an arm fails in both results, as alone. */
    in.mass = 0;
    dyn_trial_result two[2];
    assert_int_equal(dyn_trial_compute_pair(&p, &in, two), -1);
    assert_string_equal(two[0].reason, "no body mass");
    assert_string_equal(two[1].reason, "no body mass");
    dyn_trial_result_free(&two[0]);
    dyn_trial_result_free(&two[1]);
    free(gp);
    free(gv);
    free(ga);
    pitch_free(&f);
}

/* A point fixed in a trunk that moves and turns: its lab path taken back into T is the point,
 * its rates zero; the trunk frame composed here (MODEL.md 3, heading +X). */
static void test_ghjc_path(void **state)
{
    (void)state;
    enum { N = 80 };
    const double g[3] = {0.021, -0.187, 0.446}, dir[3] = {1, 0, 0};
    double q[N * NQ] = {0}, lab[N * 3];
    for (size_t i = 0; i < N; i++) {
        double t = (double)i / 250.0, *qi = &q[i * NQ];
        qi[0] = 0.3 * t;
        qi[1] = 0.05 * sin(3 * t);
        qi[2] = 1.1;
        qi[3] = 0.2 + 0.4 * t;
        qi[4] = 0.1 * sin(5 * t);
        qi[5] = -1.5 + 2.0 * t;
        double ct = cos(qi[3]), st = sin(qi[3]), cl = cos(-qi[4]), sl = sin(-qi[4]), cr = cos(qi[5]), sr = sin(qi[5]);
        const double Ry[9] = {ct, 0, st, 0, 1, 0, -st, 0, ct};
        const double Rx[9] = {1, 0, 0, 0, cl, -sl, 0, sl, cl};
        const double Rz[9] = {cr, -sr, 0, sr, cr, 0, 0, 0, 1};
        double A[9], R[9];
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                A[3 * r + c] = Ry[3 * r] * Rx[c] + Ry[3 * r + 1] * Rx[3 + c] + Ry[3 * r + 2] * Rx[6 + c];
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                R[3 * r + c] = A[3 * r] * Rz[c] + A[3 * r + 1] * Rz[3 + c] + A[3 * r + 2] * Rz[6 + c];
        for (int r = 0; r < 3; r++)
            lab[3 * i + (size_t)r] = qi[r] + R[3 * r] * g[0] + R[3 * r + 1] * g[1] + R[3 * r + 2] * g[2];
    }
    lab[3 * 7] = NAN; /* a frame without a GHJC */
    for (int spline = 0; spline < 2; spline++) {
        double *path, *vel, *acc, mean[3];
        char why[200];
        int rc = dyn_trial_ghjc_path(lab, q, N, dir, 250.0, spline, 15.0, &path, &vel, &acc, mean, why, sizeof why);
        if (rc)
            print_error("%s\n", why);
        assert_int_equal(rc, 0);
        assert_true(isnan(path[3 * 7]));
        for (int c = 0; c < 3; c++) {
            KT_NEAR(path[3 * 40 + (size_t)c], g[c], 1e-12);
            KT_NEAR(mean[c], g[c], 1e-12);
            if (!spline) {
                KT_NEAR(vel[3 * 40 + (size_t)c], 0.0, 1e-9);
                KT_NEAR(acc[3 * 40 + (size_t)c], 0.0, 1e-6);
            }
        }
        free(path);
        free(vel);
        free(acc);
    }
    double *path, *vel, *acc, mean[3];
    char why[200];
    assert_int_equal(dyn_trial_ghjc_path(lab, q, N, dir, 0.0, 0, 15.0, &path, &vel, &acc, mean, why, sizeof why), -1);
    assert_non_null(strstr(why, "point rate"));
    assert_null(path);
    for (size_t i = 0; i < N * 3; i++)
        lab[i] = NAN;
    assert_int_equal(dyn_trial_ghjc_path(lab, q, N, dir, 250.0, 0, 15.0, &path, &vel, &acc, mean, why, sizeof why), -1);
    assert_non_null(strstr(why, "no frame has a GHJC path"));
}

/* The heading frame of a session throwing along +Y (H's columns: +Y, -X, +Z): the trunk's
 * lab position (x, y, z) becomes (y, -x, z) in it, angles are left alone, and a frame with a
 * value that is not finite is no longer valid. */
static void test_heading_frames(void **state)
{
    (void)state;
    const double H[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
    double q[2 * NQ], qd[2 * NQ], qdd[2 * NQ];
    for (size_t k = 0; k < 2 * NQ; k++)
        q[k] = qd[k] = qdd[k] = 0.1 * (double)k + 0.37;
    qdd[NQ + 11] = NAN;
    unsigned char valid[2] = {1, 1};
    dyn_trial_heading_frames(H, 2, q, qd, qdd, valid);
    KT_NEAR(q[0], 0.1 * 1 + 0.37, 1e-15);
    KT_NEAR(q[1], -0.37, 1e-15);
    KT_NEAR(qd[2], 0.1 * 2 + 0.37, 1e-15);
    KT_NEAR(qdd[NQ + 0], 0.1 * (NQ + 1) + 0.37, 1e-15);
    KT_NEAR(q[7], 0.1 * 7 + 0.37, 0.0);
    assert_int_equal(valid[0], 1);
    assert_int_equal(valid[1], 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_closed_form),
        cmocka_unit_test(test_pitch_engines_agree),
        cmocka_unit_test(test_pair_equals_single),
        cmocka_unit_test(test_ghjc_path),
        cmocka_unit_test(test_heading_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
