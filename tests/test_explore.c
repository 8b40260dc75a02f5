/* test_explore.c - the explorer stages end to end through a database (src/explore/explore.h;
 * MODEL.md 8 and 10).
 *
 * The group setup writes a one-pitcher synthetic cohort with EMG (src/synth/synth.h), imports
 * it (src/ingest/ingest.h) and computes kinematics and Lagrange dynamics; each test works on its own
 * copy of that database.  Expected values come from outside the stage:
 * - whatif: body mass x 1.1 scales every rigid-body (net) peak by 1.1 (every segment mass is a
 *   fraction of it); a muscle's stiffness changes only the rows of the coordinates it spans
 *   (model.h's spans) and there only its own component and drive; an angle or velocity
 *   change is recomputed here from the window's closed form inside the cycle (w = 1, W =
 *   ramp / 2 + t - t_FC, the integral of the quintic smoothstep being 1/2) and the engine;
 * - simulate / calibrate: the stored elbow motion is replaced by a simulation with known
 *   constants (a 'truth' set), so the fit must recover them and the fitted set must
 *   reproduce the motion; compute with model_param muscle_set = the fitted set must store
 *   the tensions of MODEL.md 5's law with the fitted constants;
 * - emg: the envelope chain and Marras moment written again here from emg.h's definitions,
 *   and Pearson r recomputed from the stored BLOBs;
 * - every bad input gives its one-line error and stores nothing. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "dyn/lagrange.h"
#include "dyn/model.h"
#include "dyn/muscle.h"
#include "explore/explore.h"
#include "ingest/ingest.h"
#include "sim/whatif.h"
#include "synth/synth.h"
#include "testutil.h"

#define NQ 13
#define NM 5

#define ASSERT_NEAR(a, b, tol)                                                                  \
    do {                                                                                        \
        double a_ = (a), b_ = (b), t_ = (tol);                                                  \
        if (!(fabs(a_ - b_) <= t_)) {                                                           \
            print_error("%s = %.15g, expected %s = %.15g (tolerance %g) at %s:%d\n", #a, a_, #b, \
                        b_, t_, __FILE__, __LINE__);                                            \
            fail();                                                                             \
        }                                                                                       \
    } while (0)

static char tmpdir[256], base_db[320];
static long long pitch_id, model_id;

/* ---- helpers ------------------------------------------------------------------------------ */

static void exec(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        print_error("SQL failed: %s\n%s\n", msg ? msg : "", sql);
        sqlite3_free(msg);
        fail();
    }
}

static long long q_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

static double q_dbl(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    double v = sqlite3_column_type(st, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

static double get_f64(const unsigned char *b)
{
    uint64_t u = 0;
    for (int k = 7; k >= 0; k--)
        u = u << 8 | b[k];
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static void put_f64(unsigned char *b, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    for (int k = 0; k < 8; k++, u >>= 8)
        b[k] = (unsigned char)(u & 0xff);
}

/* The BLOB of the first row of sql (with ?1 = id) as bytes (*n of them), malloc'd. */
static unsigned char *q_blob(sqlite3 *db, const char *sql, long long id, size_t *n)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    sqlite3_bind_int64(st, 1, id);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    /* Stored series are compressed (src/base/blob.h): decoded here into the raw little-endian
     * layout pitchlab wrote before, float32 for samples, float64 for derived series, which
     * the tests edit in place and store back (blob.h still reads that layout). */
    const void *raw = sqlite3_column_blob(st, 0);
    size_t len = (size_t)sqlite3_column_bytes(st, 0), width = strstr(sql, "samples") ? 4 : 8;
    size_t count = blob_count(raw, len, width);
    assert_true(count != (size_t)-1);
    *n = width * count;
    unsigned char *b = malloc(*n ? *n : 1);
    assert_non_null(b);
    if (width == 4) {
        float *f = malloc((count ? count : 1) * sizeof *f);
        assert_non_null(f);
        assert_int_equal(blob_decode_f32(raw, len, count, f), BLOB_OK);
        memcpy(b, f, *n); /* little-endian float32, as on this machine */
        free(f);
    } else {
        double *d = malloc((count ? count : 1) * sizeof *d);
        assert_non_null(d);
        assert_int_equal(blob_decode(raw, len, count, d), BLOB_OK);
        for (size_t i = 0; i < count; i++)
            put_f64(b + 8 * i, d[i]);
        free(d);
    }
    sqlite3_finalize(st);
    return b;
}

/* A stored explorer series (blob.h's layout) of n values, decoded into a new array. */
static double *stored_series(sqlite3_stmt *st, int col, size_t n)
{
    double *v = malloc((n ? n : 1) * sizeof *v);
    assert_non_null(v);
    assert_int_equal(db_column_series_count(st, col, 8), n);
    assert_int_equal(db_column_series(st, col, n, v), BLOB_OK);
    return v;
}

/* Stored x against the computed series c: each value on the series' grid (blob.h: within
 * 2^-17 of the largest magnitude), NaN where c is NaN. */
static void assert_on_grid(const double *x, const double *c, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(c[i]))
            m = fmax(m, fabs(c[i]));
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(c[i])) {
            assert_true(isnan(x[i]));
            continue;
        }
        assert_true(fabs(x[i] - c[i]) <= ldexp(m, -17));
    }
}

/* A private copy of the computed database. */
static sqlite3 *open_copy(const char *name)
{
    char path[400], cmd[900];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    snprintf(cmd, sizeof cmd, "cp '%s' '%s'", base_db, path);
    assert_int_equal(system(cmd), 0);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    return db;
}

static int group_setup(void **state)
{
    (void)state;
    gsl_set_error_handler_off(); /* as main.c: the modules report GSL's failures themselves */
    if (tu_mkdtemp(tmpdir, sizeof tmpdir, "explore"))
        return -1;
    synth_options so;
    synth_options_default(&so);
    so.n_pitchers = 1;
    so.type_mask = 1u << SYNTH_FF;
    so.pitches = 1;
    so.seed = 5;
    so.emg = 1;
    so.threads = 1;
    so.left_fraction = 0;
    synth_cohort *c = NULL;
    synth_error se;
    if (synth_cohort_alloc(&so, &c, &se) || synth_cohort_write(c, tmpdir, NULL, &se)) {
        fprintf(stderr, "synth: %s\n", se.message);
        synth_cohort_free(c);
        return -1;
    }
    synth_cohort_free(c);
    snprintf(base_db, sizeof base_db, "%s/base.db", tmpdir);
    sqlite3 *db;
    pl_err err;
    FILE *quiet = fopen("/dev/null", "w");
    char path[400];
    char *paths[] = {tmpdir};
    size_t nrows;
    ingest_options io = {.msg = quiet, .jobs = 1};
    ingest_stats is;
    compute_kin_options ko = {.jobs = 1, .msg = quiet};
    compute_kin_stats ks;
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE, .jobs = 1, .msg = quiet};
    compute_dyn_stats ds;
    int rc = db_open(base_db, DB_OPEN_CREATE, &db, &err);
    if (!rc) {
        snprintf(path, sizeof path, "%s/subjects.csv", tmpdir);
        rc = ingest_subjects_csv(db, path, &nrows, &err);
    }
    if (!rc) {
        snprintf(path, sizeof path, "%s/trials.csv", tmpdir);
        rc = ingest_trials_csv(db, path, &nrows, &err);
    }
    if (!rc)
        rc = ingest_c3d(db, paths, 1, &io, &is, &err);
    if (!rc)
        rc = compute_kin(db, &ko, &ks, &err);
    if (!rc)
        rc = compute_dyn_run(db, &dopt, &ds, &err);
    if (rc)
        fprintf(stderr, "setup: %s\n", err.msg);
    if (quiet)
        fclose(quiet);
    if (!rc) {
        sqlite3_stmt *st;
        sqlite3_prepare_v2(db, "SELECT (SELECT id FROM trial WHERE kind = 'pitch'), "
                               "(SELECT id FROM trial WHERE kind = 'model')", -1, &st, NULL);
        if (sqlite3_step(st) == SQLITE_ROW) {
            pitch_id = sqlite3_column_int64(st, 0);
            model_id = sqlite3_column_int64(st, 1);
        }
        sqlite3_finalize(st);
    }
    db_close(db);
    return rc || pitch_id < 1 ? -1 : 0;
}

static int group_teardown(void **state)
{
    (void)state;
    tu_rmtree(tmpdir);
    return 0;
}

static const explore_whatif_peak *find_peak(const explore_whatif_result *r, const char *quantity)
{
    for (size_t k = 0; k < r->npeak; k++)
        if (!strcmp(r->peaks[k].quantity, quantity))
            return &r->peaks[k];
    return NULL;
}

/* The coordinate a quantity belongs to (the longest coordinate name followed by '_'). */
static size_t quantity_coord(const char *q)
{
    size_t best = NQ, blen = 0;
    for (size_t c = 0; c < NQ; c++) {
        const char *n = sim_whatif_coord_name(c);
        size_t l = strlen(n);
        if (l > blen && !strncmp(q, n, l) && q[l] == '_') {
            best = c;
            blen = l;
        }
    }
    assert_true(best < NQ);
    return best;
}

static int run_whatif(sqlite3 *db, const char *change, explore_whatif_result **r, pl_err *err)
{
    const char *ch[1] = {change};
    explore_whatif_opts o = {.trial_id = pitch_id, .changes = ch, .nchange = 1};
    return explore_whatif(db, &o, r, err);
}

/* ---- whatif --------------------------------------------------------------------------------- */

static void test_whatif_body_mass(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("mass.db");
    size_t nq0, nn0;
    unsigned char *q0 = q_blob(db, "SELECT q FROM trial_kinematics WHERE trial_id = ?1", pitch_id, &nq0);
    unsigned char *n0 = q_blob(db, "SELECT net FROM trial_dynamics WHERE trial_id = ?1", pitch_id, &nn0);
    explore_whatif_result *r = NULL;
    pl_err err;
    assert_int_equal(run_whatif(db, "body_mass*=1.1", &r, &err), PL_OK);
    assert_int_equal(r->cycle_window, 1);
    /* Every coordinate: net and drive, plus the muscles that span it (2 + 2 + 3 x 3 + ...). */
    size_t nnet = 0;
    for (size_t k = 0; k < r->npeak; k++) {
        const explore_whatif_peak *p = &r->peaks[k];
        size_t len = strlen(p->quantity);
        assert_true(isfinite(p->baseline));
        if (len > 4 && !strcmp(p->quantity + len - 4, "_net")) {
            ASSERT_NEAR(p->changed, 1.1 * p->baseline, 1e-12 * fabs(p->baseline));
            assert_int_equal(p->changed_frame, p->baseline_frame);
            nnet++;
        } else if (strstr(p->quantity, "_drive") == NULL) {
            /* a muscle's own moment depends on the geometry alone */
            assert_true(p->changed == p->baseline);
        }
    }
    assert_int_equal(nnet, NQ);
    assert_int_equal(r->npeak, NQ * 2 + 2 + 3 * 3);
    assert_int_equal(r->scenario_id, 0);
    explore_whatif_free(r);
    /* Nothing in the stored trial changed, nothing was stored. */
    size_t nq1, nn1;
    unsigned char *q1 = q_blob(db, "SELECT q FROM trial_kinematics WHERE trial_id = ?1", pitch_id, &nq1);
    unsigned char *n1 = q_blob(db, "SELECT net FROM trial_dynamics WHERE trial_id = ?1", pitch_id, &nn1);
    assert_true(nq0 == nq1 && !memcmp(q0, q1, nq0));
    assert_true(nn0 == nn1 && !memcmp(n0, n1, nn0));
    assert_int_equal(q_int(db, "SELECT count(*) FROM whatif_scenario"), 0);
    free(q0);
    free(q1);
    free(n0);
    free(n1);
    db_close(db);
}

static void test_whatif_stiffness(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("stiff.db");
    compute_dyn_trial *ct = NULL;
    pl_err err;
    assert_int_equal(compute_dyn_load_trial(db, pitch_id, "lagrange", NULL, &ct, &err), PL_OK);
    unsigned char spans[DYN_MODEL_MAX_COORDS];
    assert_int_equal(dyn_model_muscle_spans(&ct->model, DYN_MODEL_ARM_INFRASPINATUS, spans), 0);
    compute_dyn_trial_free(ct);
    explore_whatif_result *r = NULL;
    assert_int_equal(run_whatif(db, "infraspinatus.stiffness*=2", &r, &err), PL_OK);
    size_t changed = 0;
    for (size_t k = 0; k < r->npeak; k++) {
        const explore_whatif_peak *p = &r->peaks[k];
        size_t c = quantity_coord(p->quantity);
        const char *comp = p->quantity + strlen(sim_whatif_coord_name(c)) + 1;
        int moves = spans[c] && (!strcmp(comp, "infraspinatus") || !strcmp(comp, "drive"));
        if (moves) {
            assert_true(p->changed != p->baseline);
            changed++;
        } else {
            assert_true(p->changed == p->baseline);
        }
    }
    assert_int_equal(changed, 6); /* gh_abduction, gh_horizontal_abduction, gh_rotation x 2 */
    explore_whatif_free(r);
    db_close(db);
}

/* Peaks of the net moments recomputed here from changed inputs over [i0, i1). */
static void net_peaks(const dyn_model *m, const double *q, const double *qd, const double *qdd,
                      const unsigned char *valid, size_t i0, size_t i1, double peak[NQ])
{
    for (size_t c = 0; c < NQ; c++)
        peak[c] = 0;
    for (size_t i = i0; i < i1; i++) {
        dyn_lagrange_result lr;
        if (!valid[i])
            continue;
        assert_int_equal(dyn_lagrange_inverse(m, &q[i * NQ], &qd[i * NQ], &qdd[i * NQ], &lr), 0);
        for (size_t c = 0; c < NQ; c++)
            if (fabs(lr.net[c]) > fabs(peak[c]))
                peak[c] = lr.net[c];
    }
}

static void test_whatif_angle_velocity(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("angle.db");
    compute_dyn_trial *ct = NULL;
    pl_err err;
    assert_int_equal(compute_dyn_load_trial(db, pitch_id, "lagrange", NULL, &ct, &err), PL_OK);
    assert_true(ct->have_events);
    assert_int_equal(ct->ball_release, -1); /* the Lagrange model carries no ball by default */
    const size_t n = ct->nframes, fc = ct->ev_frame[0], mir = ct->ev_frame[3];
    const double rate = ct->rate, ramp = q_dbl(db, "SELECT value FROM model_param WHERE name = 'whatif_ramp_s'");
    double *q = malloc(n * NQ * sizeof *q), *qd = malloc(n * NQ * sizeof *qd);
    assert_non_null(q);
    assert_non_null(qd);
    double peak[NQ];

    /* trunk_lean += 10 deg: inside the window the angle moves by 10 deg, its rates stay. */
    explore_whatif_result *r = NULL;
    assert_int_equal(run_whatif(db, "trunk_lean+=10deg", &r, &err), PL_OK);
    assert_int_equal(r->frame_from, fc);
    assert_int_equal(r->frame_to, mir + 1);
    memcpy(q, ct->q, n * NQ * sizeof *q);
    for (size_t i = fc; i <= mir; i++)
        q[i * NQ + DYN_MODEL_ARM_TRUNK_LEAN] += 10.0 * M_PI / 180.0;
    net_peaks(&ct->model, q, ct->qd, ct->qdd, ct->valid, fc, mir + 1, peak);
    for (size_t c = 0; c < NQ; c++) {
        char name[64];
        snprintf(name, sizeof name, "%s_net", sim_whatif_coord_name(c));
        const explore_whatif_peak *p = find_peak(r, name);
        assert_non_null(p);
        ASSERT_NEAR(p->changed, peak[c], 1e-12 * fabs(peak[c]) + 1e-12);
    }
    const explore_whatif_peak *lean = find_peak(r, "trunk_lean_net");
    assert_true(lean->changed != lean->baseline);
    explore_whatif_free(r);

    /* gh_rotation_velocity += 500 deg/s: qd + d, the angle its integral d W, qdd unchanged. */
    assert_int_equal(run_whatif(db, "gh_rotation_velocity+=500dps", &r, &err), PL_OK);
    const double d = 500.0 * M_PI / 180.0, t_fc = (double)fc / rate;
    memcpy(q, ct->q, n * NQ * sizeof *q);
    memcpy(qd, ct->qd, n * NQ * sizeof *qd);
    for (size_t i = fc; i <= mir; i++) {
        double W = ramp / 2 + ((double)i / rate - t_fc);
        q[i * NQ + DYN_MODEL_ARM_GH_AXIAL] += d * W;
        qd[i * NQ + DYN_MODEL_ARM_GH_AXIAL] += d;
    }
    net_peaks(&ct->model, q, qd, ct->qdd, ct->valid, fc, mir + 1, peak);
    for (size_t c = 0; c < NQ; c++) {
        char name[64];
        snprintf(name, sizeof name, "%s_net", sim_whatif_coord_name(c));
        const explore_whatif_peak *p = find_peak(r, name);
        ASSERT_NEAR(p->changed, peak[c], 1e-9 * fabs(peak[c]) + 1e-9);
    }
    explore_whatif_free(r);
    free(q);
    free(qd);
    compute_dyn_trial_free(ct);

    /* A trial without events: the change holds over the whole trial (the constant window). */
    assert_int_equal(compute_dyn_load_trial(db, model_id, "lagrange", NULL, &ct, &err), PL_OK);
    assert_false(ct->have_events);
    const char *lean10[1] = {"trunk_lean+=10deg"};
    explore_whatif_opts mo = {.trial_id = model_id, .changes = lean10, .nchange = 1};
    assert_int_equal(explore_whatif(db, &mo, &r, &err), PL_OK);
    assert_int_equal(r->cycle_window, 0);
    assert_int_equal(r->frame_from, 0);
    assert_int_equal(r->frame_to, ct->nframes);
    q = malloc(ct->nframes * NQ * sizeof *q);
    assert_non_null(q);
    memcpy(q, ct->q, ct->nframes * NQ * sizeof *q);
    for (size_t i = 0; i < ct->nframes; i++)
        q[i * NQ + DYN_MODEL_ARM_TRUNK_LEAN] += 10.0 * M_PI / 180.0;
    net_peaks(&ct->model, q, ct->qd, ct->qdd, ct->valid, 0, ct->nframes, peak);
    ASSERT_NEAR(find_peak(r, "trunk_lean_net")->changed, peak[DYN_MODEL_ARM_TRUNK_LEAN],
                1e-12 * fabs(peak[DYN_MODEL_ARM_TRUNK_LEAN]));
    ASSERT_NEAR(find_peak(r, "gh_rotation_net")->changed, peak[DYN_MODEL_ARM_GH_AXIAL], 1e-12 * fabs(peak[DYN_MODEL_ARM_GH_AXIAL]));
    explore_whatif_free(r);
    free(q);
    compute_dyn_trial_free(ct);

    /* Several changes at once, saved; the name cannot be taken twice. */
    const char *two[2] = {"gh_abduction-=15deg", "biceps.rest_length+=2cm"};
    explore_whatif_opts o = {.trial_id = pitch_id, .changes = two, .nchange = 2, .save_name = "abd15"};
    assert_int_equal(explore_whatif(db, &o, &r, &err), PL_OK);
    assert_true(r->scenario_id > 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM whatif_peak"), (long long)r->npeak);
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT changed FROM whatif_peak WHERE quantity = 'gh_abduction_net'");
    ASSERT_NEAR(q_dbl(db, sql), find_peak(r, "gh_abduction_net")->changed, 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM whatif_scenario WHERE name = 'abd15' AND "
                               "changes = 'gh_abduction-=15deg' || char(10) || 'biceps.rest_length+=2cm'"), 1);
    explore_whatif_free(r);
    assert_int_equal(explore_whatif(db, &o, &r, &err), PL_EUSAGE);
    assert_null(r);
    assert_non_null(strstr(err.msg, "stored already"));
    db_close(db);
}

static void test_whatif_bad(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("wbad.db");
    explore_whatif_result *r = NULL;
    pl_err err;
    assert_int_equal(run_whatif(db, "trunk_lean+=10", &r, &err), PL_EUSAGE);
    assert_non_null(strstr(err.msg, "trunk_lean+=10"));
    assert_int_equal(run_whatif(db, "elbow.stiffness*=2", &r, &err), PL_EUSAGE);
    assert_int_equal(run_whatif(db, "body_mass-=1000kg", &r, &err), PL_EDATA);
    assert_int_equal(run_whatif(db, "biceps.rest_length-=5m", &r, &err), PL_EDATA);
    /* Changed angles stay within their joint's range (model_param joint_range_*): an absurd
     * offset, a set value beyond the range, a factor that overflows; widening the range
     * admits the set value.  (A velocity change is not range-checked: the +500 deg/s above,
     * the dissertation's scenario, integrates past the internal-rotation range.) */
    assert_int_equal(run_whatif(db, "trunk_lean+=1e308deg", &r, &err), PL_EUSAGE);
    assert_non_null(strstr(err.msg, "takes trunk_lean to"));
    assert_non_null(strstr(err.msg, "outside the joint's range -80..80 deg"));
    assert_int_equal(run_whatif(db, "elbow_flexion=400deg", &r, &err), PL_EUSAGE);
    assert_non_null(strstr(err.msg, "takes elbow_flexion to 400 deg"));
    assert_int_equal(run_whatif(db, "wrist_flexion*=1e308", &r, &err), PL_EUSAGE);
    assert_int_equal(run_whatif(db, "elbow_flexion=150deg", &r, &err), PL_OK);
    explore_whatif_free(r);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET value = 170 WHERE name = "
                                      "'joint_range_elbow_flexion_max_deg'", NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(run_whatif(db, "elbow_flexion=165deg", &r, &err), PL_OK);
    explore_whatif_free(r);
    r = NULL;
    const char *ch[1] = {"body_mass+=10kg"};
    explore_whatif_opts o = {.trial_id = 999, .changes = ch, .nchange = 1, .save_name = "x"};
    assert_int_equal(explore_whatif(db, &o, &r, &err), PL_ENOTFOUND);
    assert_string_equal(err.msg, "no trial 999");
    o.trial_id = pitch_id;
    o.nchange = 0;
    assert_int_equal(explore_whatif(db, &o, &r, &err), PL_EUSAGE);
    assert_int_equal(explore_whatif(NULL, &o, &r, &err), PL_EUSAGE);
    assert_null(r);
    assert_int_equal(q_int(db, "SELECT count(*) FROM whatif_scenario"), 0);
    db_close(db);
}

/* ---- simulate, calibrate, compute ------------------------------------------------------------ */

static void insert_set(sqlite3 *db, const char *name, const double k1[2], const double mu[2])
{
    char sql[600];
    snprintf(sql, sizeof sql,
             "INSERT INTO muscle_param_set (name, source, units, created_at) VALUES ('%s', 'calibrated', 'SI', 'now');"
             "INSERT INTO muscle_param_value (set_id, muscle, k1, mu) SELECT id, 'biceps', %.17g, %.17g "
             "FROM muscle_param_set WHERE name = '%s';"
             "INSERT INTO muscle_param_value (set_id, muscle, k1, mu) SELECT id, 'triceps', %.17g, %.17g "
             "FROM muscle_param_set WHERE name = '%s';",
             name, k1[0], mu[0], name, k1[1], mu[1], name);
    exec(db, sql);
}

static void test_simulate_calibrate_compute(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("cal.db");
    pl_err err;
    compute_dyn_trial *ct = NULL;
    assert_int_equal(compute_dyn_load_trial(db, pitch_id, "lagrange", NULL, &ct, &err), PL_OK);
    /* Known constants, well away from the defaults the fit starts at. */
    double k1[2], mu[2];
    k1[0] = 2.5 * ct->model.muscle[DYN_MODEL_ARM_BICEPS].law.k1;
    mu[0] = 0.6 * ct->model.muscle[DYN_MODEL_ARM_BICEPS].law.mu;
    k1[1] = 0.5 * ct->model.muscle[DYN_MODEL_ARM_TRICEPS].law.k1;
    mu[1] = 1.8 * ct->model.muscle[DYN_MODEL_ARM_TRICEPS].law.mu;
    const size_t n = ct->nframes;
    compute_dyn_trial_free(ct);
    insert_set(db, "truth", k1, mu);

    /* The elbow motion those constants produce replaces the stored one. */
    explore_simulate_opts so = {.trial_id = pitch_id, .free_coords = "elbow_flexion", .rtol = 1e-10, .atol = 1e-12,
                           .muscle_set = "truth"};
    explore_simulate_result *sr = NULL;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    assert_int_equal(sr->simulation_id, 0);
    assert_int_equal(sr->ncoord, 1);
    assert_string_equal(sr->coord[0].name, "elbow_flexion");
    const size_t i0 = sr->frame_from, i1 = sr->frame_to;
    size_t bq, bd;
    unsigned char *Q = q_blob(db, "SELECT q FROM trial_kinematics WHERE trial_id = ?1", pitch_id, &bq);
    unsigned char *QD = q_blob(db, "SELECT qd FROM trial_kinematics WHERE trial_id = ?1", pitch_id, &bd);
    assert_int_equal(bq, 8 * n * NQ);
    for (size_t i = i0; i < i1; i++) {
        put_f64(Q + 8 * (i * NQ + DYN_MODEL_ARM_ELBOW_FLEX), sr->coord[0].simulated[i - i0]);
        put_f64(QD + 8 * (i * NQ + DYN_MODEL_ARM_ELBOW_FLEX), sr->coord[0].simulated_rate[i - i0]);
    }
    explore_simulate_free(sr);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "UPDATE trial_kinematics SET q = ?1, qd = ?2 WHERE trial_id = ?3", -1,
                                        &st, NULL), SQLITE_OK);
    sqlite3_bind_blob(st, 1, Q, (int)bq, SQLITE_STATIC);
    sqlite3_bind_blob(st, 2, QD, (int)bd, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, pitch_id);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    free(Q);
    free(QD);

    /* With the default constants the simulation misses the motion. */
    so.muscle_set = NULL;
    so.store = 1;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    const double r_default = sr->coord[0].pearson_r, rms_default = sr->coord[0].rms;
    assert_true(sr->simulation_id > 0);
    explore_simulate_free(sr);
    assert_true(rms_default > 1e-3);

    /* A fit that cannot converge in one iteration stores nothing. */
    explore_calibrate_opts co = {.trial_id = pitch_id, .name = "fitted", .rtol = 1e-10, .atol = 1e-12, .max_iter = 1};
    explore_calibrate_result *cr = NULL;
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "did not converge"));
    assert_null(cr);
    assert_int_equal(q_int(db, "SELECT count(*) FROM muscle_param_set WHERE name = 'fitted'"), 0);

    /* The fit recovers the constants (noise-free data: 1 %). */
    co.max_iter = 0;
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_OK);
    assert_int_equal(cr->nparam, 4);
    const double truth[4] = {k1[0], mu[0], k1[1], mu[1]};
    static const char *const pname[4] = {"biceps.k1", "biceps.mu", "triceps.k1", "triceps.mu"};
    for (size_t j = 0; j < 4; j++) {
        assert_string_equal(cr->param[j], pname[j]);
        ASSERT_NEAR(cr->value[j], truth[j], 0.01 * truth[j]);
    }
    assert_true(cr->set_id > 0);
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT k1 FROM muscle_param_value v JOIN muscle_param_set s ON s.id = v.set_id "
                              "WHERE s.name = 'fitted' AND v.muscle = 'biceps'");
    ASSERT_NEAR(q_dbl(db, sql), cr->value[0], 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM muscle_param_value v JOIN muscle_param_set s ON s.id = v.set_id "
                               "WHERE s.name = 'fitted' AND k2 IS NULL AND k1_se > 0 AND mu_se > 0"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM muscle_param_set WHERE name = 'fitted' AND source = 'calibrated' "
                               "AND target = 'motion' AND free_coords = 'elbow_flexion' AND units = 'SI' "
                               "AND rtol = 1e-10 AND atol = 1e-12 AND max_iter = 100 AND xtol > 0 "
                               "AND pitchlab_series(residuals) = nresid"), 1);
    const double fitted_k1 = cr->value[0], fitted_mu = cr->value[1];
    free(cr);
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_EUSAGE); /* the name is taken */

    /* Simulating with the fitted set reproduces the motion: the data are that model's output
     * up to the ODE tolerances and the constants to the fit's convergence, so r > 0.999. */
    so.muscle_set = "fitted";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    assert_true(sr->coord[0].pearson_r > 0.999);
    assert_true(sr->coord[0].pearson_r > r_default || !isfinite(r_default));
    assert_true(sr->coord[0].rms < 0.01 * rms_default);
    explore_simulate_free(sr);

    /* compute with the fitted set: the stored biceps tension is MODEL.md 5's law with it. */
    exec(db, "UPDATE model_param SET text_value = 'fitted' WHERE name = 'muscle_set'");
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE, .trial_id = pitch_id, .jobs = 1};
    compute_dyn_stats ds;
    assert_int_equal(compute_dyn_run(db, &dopt, &ds, &err), PL_OK);
    assert_int_equal(ds.computed, 1);
    assert_int_equal(compute_dyn_load_trial(db, pitch_id, "lagrange", NULL, &ct, &err), PL_OK);
    const dyn_muscle_law *law = &ct->model.muscle[DYN_MODEL_ARM_BICEPS].law;
    assert_true(law->k1 == fitted_k1 && law->mu == fitted_mu);
    size_t bl, bv, bf;
    unsigned char *L = q_blob(db, "SELECT muscle_length FROM trial_dynamics WHERE trial_id = ?1", pitch_id, &bl);
    unsigned char *V = q_blob(db, "SELECT muscle_velocity FROM trial_dynamics WHERE trial_id = ?1", pitch_id, &bv);
    unsigned char *F = q_blob(db, "SELECT muscle_force FROM trial_dynamics WHERE trial_id = ?1", pitch_id, &bf);
    /* l, v and f are stored on grids of 2^-17 of each column's largest magnitude
     * (src/base/blob.h), roundings which the law's terms carry into want. */
    double gl = 0, gv = 0, gf = 0;
    for (size_t i = 0; i < bl / 8 / NM; i++) {
        gl = fmax(gl, fabs(get_f64(L + 8 * (i * NM))));
        gv = fmax(gv, fabs(get_f64(V + 8 * (i * NM))));
        gf = fmax(gf, fabs(get_f64(F + 8 * (i * NM))));
    }
    gl *= 7.63e-6;
    gv *= 7.63e-6;
    gf *= 7.63e-6;
    for (size_t i = i0; i < i1; i++) {
        double l = get_f64(L + 8 * (i * NM)), v = get_f64(V + 8 * (i * NM)), f = get_f64(F + 8 * (i * NM));
        double want = fitted_k1 * (l - law->e1) + law->k2 * (l - law->e2) + dyn_muscle_alpha(law, v) * fitted_mu * v;
        double scale = fabs(fitted_k1 * l) + fabs(law->k2 * l) + fabs(dyn_muscle_alpha(law, v) * fitted_mu * v);
        ASSERT_NEAR(f, want, 2.4e-7 * (scale + fabs(want)) + (fabs(fitted_k1) + fabs(law->k2)) * gl +
                                 2 * fabs(fitted_mu) * gv + gf + 1e-9);
    }
    free(L);
    free(V);
    free(F);
    compute_dyn_trial_free(ct);
    /* The dissertation's set is in unknown units: compute refuses it, naming why. */
    exec(db, "UPDATE model_param SET text_value = 'dissertation' WHERE name = 'muscle_set'");
    assert_int_equal(compute_dyn_run(db, &dopt, &ds, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "not in SI units"));
    exec(db, "UPDATE model_param SET text_value = 'no_such_set' WHERE name = 'muscle_set'");
    assert_int_equal(compute_dyn_run(db, &dopt, &ds, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "does not exist"));
    db_close(db);
}

/* Writes simulated elbow angles and rates over [i0, i1) into the stored kinematics. */
static void replace_elbow(sqlite3 *db, const explore_simulate_result *sr)
{
    size_t bq, bd;
    unsigned char *Q = q_blob(db, "SELECT q FROM trial_kinematics WHERE trial_id = ?1", pitch_id, &bq);
    unsigned char *QD = q_blob(db, "SELECT qd FROM trial_kinematics WHERE trial_id = ?1", pitch_id, &bd);
    for (size_t i = sr->frame_from; i < sr->frame_to; i++) {
        put_f64(Q + 8 * (i * NQ + DYN_MODEL_ARM_ELBOW_FLEX), sr->coord[0].simulated[i - sr->frame_from]);
        put_f64(QD + 8 * (i * NQ + DYN_MODEL_ARM_ELBOW_FLEX), sr->coord[0].simulated_rate[i - sr->frame_from]);
    }
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "UPDATE trial_kinematics SET q = ?1, qd = ?2 WHERE trial_id = ?3", -1,
                                        &st, NULL), SQLITE_OK);
    sqlite3_bind_blob(st, 1, Q, (int)bq, SQLITE_STATIC);
    sqlite3_bind_blob(st, 2, QD, (int)bd, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, pitch_id);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    free(Q);
    free(QD);
}

/* The phase-switched law is fitted too, stored as phase 1, and simulate applies it. */
static void test_calibrate_switch(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("switch.db");
    pl_err err;
    explore_simulate_opts so = {.trial_id = pitch_id, .free_coords = "elbow_flexion", .rtol = 1e-10, .atol = 1e-12};
    explore_simulate_result *sr = NULL;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    /* A threshold half way through the elbow's excursion, so the switch fires inside. */
    const double *e = sr->coord[0].simulated;
    double lo = e[0], hi = e[0];
    for (size_t j = 0; j < sr->frames; j++) {
        lo = fmin(lo, e[j]);
        hi = fmax(hi, e[j]);
    }
    int rising = hi - e[0] >= e[0] - lo;
    double thr = rising ? 0.5 * (e[0] + hi) : 0.5 * (e[0] + lo);
    explore_simulate_free(sr);
    char truth[128], start[128];
    snprintf(truth, sizeof truth, "elbow_flexion%c%.6f:biceps.damping*=3", rising ? '>' : '<', thr);
    snprintf(start, sizeof start, "elbow_flexion%c%.6f:biceps.damping*=1", rising ? '>' : '<', thr);
    const char *sw[1] = {truth};
    so.switches = sw;
    so.nswitch = 1;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    assert_true(isfinite(sr->switch_time[0]));
    replace_elbow(db, sr);
    explore_simulate_free(sr);

    compute_dyn_trial *ct = NULL;
    assert_int_equal(compute_dyn_load_trial(db, pitch_id, "lagrange", NULL, &ct, &err), PL_OK);
    const double mu0 = ct->model.muscle[DYN_MODEL_ARM_BICEPS].law.mu;
    compute_dyn_trial_free(ct);
    sw[0] = start;
    explore_calibrate_opts co = {.trial_id = pitch_id, .name = "phased", .muscles = "biceps", .fields = "mu",
                           .switches = sw, .nswitch = 1, .rtol = 1e-10, .atol = 1e-12};
    explore_calibrate_result *cr = NULL;
    int crc = explore_calibrate(db, &co, &cr, &err);
    if (crc)
        print_error("calibrate: %s\n", err.msg);
    assert_int_equal(crc, PL_OK);
    assert_int_equal(cr->nparam, 2);
    assert_string_equal(cr->param[0], "biceps.mu");
    assert_string_equal(cr->param[1], "biceps.mu@1");
    ASSERT_NEAR(cr->value[0], mu0, 0.01 * mu0);
    ASSERT_NEAR(cr->value[1], 3 * mu0, 0.03 * mu0);
    free(cr);
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM muscle_param_value v JOIN muscle_param_set s ON s.id = v.set_id "
                              "WHERE s.name = 'phased' AND v.phase = 1 AND v.phase_switch = '%s'", start);
    assert_int_equal(q_int(db, sql), 1);
    /* simulate with the set applies its switch (and only its switch) */
    so.switches = NULL;
    so.nswitch = 0;
    so.muscle_set = "phased";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    assert_int_equal(sr->nswitch, 1);
    assert_true(isfinite(sr->switch_time[0]));
    assert_true(sr->coord[0].pearson_r > 0.999);
    explore_simulate_free(sr);
    db_close(db);
}

static void test_simulate_bad(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("sbad.db");
    pl_err err;
    explore_simulate_result *sr = NULL;
    explore_simulate_opts so = {.trial_id = pitch_id, .free_coords = "elbow_flexion", .locked_coords = "elbow_flexion",
                           .rtol = NAN, .atol = NAN, .store = 1};
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    assert_string_equal(err.msg, "coordinate elbow_flexion is both free and locked");
    so.locked_coords = "wrist_flexion";
    so.load_mass_kg = -1;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    assert_non_null(strstr(err.msg, "must be >= 0 kg"));
    so.load_mass_kg = 10 * 0.45359237;
    so.max_steps = 1; /* the driver gives up at once: a diverging run */
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "diverged"));
    so.max_steps = 0;
    so.free_coords = "elbow";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.free_coords = "elbow_flexion,elbow_flexion";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.free_coords = "elbow_flexion";
    so.frame_from = 10;
    so.frame_to = 100000;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.frame_to = 11;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE); /* fewer than 3 frames */
    so.frame_from = so.frame_to = 0;
    const char *sw[1] = {"elbow_flexion>2.3:biceps.stiffness+=2"}; /* stiffness takes only *= */
    so.switches = sw;
    so.nswitch = 1;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    sw[0] = "elbow_flexion>2.3";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.nswitch = 0;
    so.rtol = -1;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.rtol = NAN;
    so.stepper = "euler";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.stepper = NULL;
    so.trial_id = 999;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_ENOTFOUND);
    so.trial_id = model_id; /* no events: the whole trial, with a load and a phase switch */
    so.frame_from = 0;
    so.frame_to = 40;
    sw[0] = "elbow_flexion>20deg:biceps.stiffness*=2";
    so.nswitch = 1;
    assert_null(sr);
    assert_int_equal(q_int(db, "SELECT count(*) FROM simulation"), 0);
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    assert_int_equal(q_int(db, "SELECT count(*) FROM simulation WHERE load_mass_kg > 4.5 AND switches IS NOT NULL"),
                     1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM simulation_coord WHERE pitchlab_series(simulated) = 40"), 1);
    explore_simulate_free(sr);
    /* Given initial conditions: the start is exactly them (a start at rest). */
    so.initial_q = "elbow_flexion=31.5deg";
    so.initial_qdot = "elbow_flexion=0dps,trunk_x=0m/s";
    so.store = 0;
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_OK);
    ASSERT_NEAR(sr->coord[0].simulated[0], 31.5 * M_PI / 180.0, 1e-15);
    ASSERT_NEAR(sr->coord[0].simulated_rate[0], 0.0, 0);
    explore_simulate_free(sr);
    so.initial_q = "elbow=1rad";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.initial_q = "elbow_flexion=1kg";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.initial_q = NULL;
    so.initial_qdot = "trunk_x=1dps";
    assert_int_equal(explore_simulate(db, &so, &sr, &err), PL_EUSAGE);
    so.initial_qdot = NULL;
    assert_null(sr);
    assert_int_equal(q_int(db, "SELECT count(*) FROM simulation"), 1);
    explore_calibrate_opts co = {.trial_id = pitch_id, .name = "c", .muscles = "elbow", .rtol = NAN, .atol = NAN};
    explore_calibrate_result *cr = NULL;
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_EUSAGE);
    co.muscles = NULL;
    co.fields = "k3";
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_EUSAGE);
    co.fields = NULL;
    co.name = "";
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_EUSAGE);
    co.name = "default";
    assert_int_equal(explore_calibrate(db, &co, &cr, &err), PL_EUSAGE);
    assert_int_equal(q_int(db, "SELECT count(*) FROM muscle_param_set"), 2);
    db_close(db);
}

/* ---- EMG -------------------------------------------------------------------------------------- */

/* emg.h's chain written again: rectify, centred moving RMS cut at the ends, frame means. */
static double *envelope(const float *v, size_t ns, size_t spf, size_t w)
{
    size_t nf = ns / spf;
    double *rms = malloc(ns * sizeof *rms), *env = malloc(nf * sizeof *env);
    assert_non_null(rms);
    assert_non_null(env);
    for (size_t k = 0; k < ns; k++) {
        long lo = (long)k - (long)(w / 2), hi = lo + (long)w - 1;
        double s = 0;
        size_t c = 0;
        for (long j = lo < 0 ? 0 : lo; j <= hi && j < (long)ns; j++, c++)
            s += fabs((double)v[j]) * fabs((double)v[j]);
        rms[k] = sqrt(s / (double)c);
    }
    for (size_t f = 0; f < nf; f++) {
        double s = 0;
        for (size_t k = 0; k < spf; k++)
            s += rms[f * spf + k];
        env[f] = s / (double)spf;
    }
    free(rms);
    return env;
}

static double pearson(const double *x, const double *y, size_t n)
{
    double mx = 0, my = 0, sxy = 0, sxx = 0, syy = 0;
    size_t c = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            mx += x[i];
            my += y[i];
            c++;
        }
    mx /= (double)c;
    my /= (double)c;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            sxy += (x[i] - mx) * (y[i] - my);
            sxx += (x[i] - mx) * (x[i] - mx);
            syy += (y[i] - my) * (y[i] - my);
        }
    return sxy / sqrt(sxx * syy);
}

static void test_emg(void **state)
{
    (void)state;
    sqlite3 *db = open_copy("emg.db");
    pl_err err;
    explore_emg_opts eo = {.trial_id = pitch_id, .gain = NAN, .store = 1};
    explore_emg_result *er = NULL;
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_OK);
    assert_int_equal(er->nmuscle, 4); /* synth writes biceps, triceps, deltoid, pectoralis EMG */
    assert_int_equal(er->window, 30);
    assert_string_equal(er->m[0].muscle, "biceps");
    assert_string_equal(er->m[0].channel, "Biceps");
    assert_string_equal(er->m[3].coord, "gh_horizontal_abduction");

    /* The biceps chain again, from the stored samples. */
    size_t bytes;
    unsigned char *b = q_blob(db, "SELECT samples FROM analog_channel WHERE trial_id = ?1 AND label = 'Biceps'",
                              pitch_id, &bytes);
    const size_t ns = bytes / 4;
    float *v = malloc(ns * sizeof *v);
    assert_non_null(v);
    memcpy(v, b, ns * sizeof *v); /* little-endian float32, as on this machine */
    free(b);
    compute_dyn_trial *ct = NULL;
    assert_int_equal(compute_dyn_load_trial(db, pitch_id, "lagrange", NULL, &ct, &err), PL_OK);
    const size_t spf = ns / ct->nframes;
    assert_int_equal(spf * ct->nframes, ns);
    double *env = envelope(v, ns, spf, 30);
    double mx = 0;
    for (size_t f = 0; f < ct->nframes; f++)
        mx = fmax(mx, env[f]);
    ASSERT_NEAR(er->m[0].mvc_max, mx, 1e-12 * mx);
    const dyn_muscle_law *law = &ct->model.muscle[DYN_MODEL_ARM_BICEPS].law;
    const double gain = 35, pcsa = q_dbl(db, "SELECT value FROM model_param WHERE name = 'muscle_biceps_pcsa_cm2'");
    for (size_t i = er->frame_from; i < er->frame_to; i++) {
        dyn_lagrange_result lr;
        assert_int_equal(dyn_lagrange_inverse(&ct->model, &ct->q[i * NQ], &ct->qd[i * NQ], &ct->qdd[i * NQ], &lr), 0);
        double l = lr.length[0], ld = lr.velocity[0], vp = fabs(ld) / law->vmax, fv;
        if (ld < 0)
            fv = vp <= 1 ? (1 - vp) / (1 + vp / law->hill_short) : 0;
        else
            fv = law->hill_len_max - (law->hill_len_max - 1) / (1 + vp / law->hill_len);
        double x = l / law->e1 - 1, F = env[i] / mx * gain * pcsa * exp(-x * x / 0.45) * fv;
        double want = -F * lr.moment_arm[0][DYN_MODEL_ARM_ELBOW_FLEX];
        ASSERT_NEAR(er->m[0].sim_emg_moment[i - er->frame_from], want, 1e-9 * fabs(want) + 1e-12);
        ASSERT_NEAR(er->m[0].model_moment[i - er->frame_from], lr.muscle_q[0][DYN_MODEL_ARM_ELBOW_FLEX], 1e-9);
    }
    free(env);
    free(v);
    compute_dyn_trial_free(ct);
    /* r stored, and equal to Pearson's r of the stored series. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM emg_result"), 4);
    for (size_t k = 0; k < er->nmuscle; k++) {
        char sql[200];
        sqlite3_stmt *st;
        snprintf(sql, sizeof sql, "SELECT emg_moment, model_moment, pearson_r FROM emg_result WHERE muscle = '%s'",
                 er->m[k].muscle);
        assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
        assert_int_equal(sqlite3_step(st), SQLITE_ROW);
        /* Stored on the derived series' grid (migration 020); r is computed before storing, from
         * the values in memory, and the stored series give it to the grid's rounding. */
        double *x = stored_series(st, 0, er->frames);
        double *y = stored_series(st, 1, er->frames);
        assert_on_grid(x, er->m[k].sim_emg_moment, er->frames);
        assert_on_grid(y, er->m[k].model_moment, er->frames);
        double r = pearson(er->m[k].sim_emg_moment, er->m[k].model_moment, er->frames);
        ASSERT_NEAR(sqlite3_column_double(st, 2), r, 1e-12);
        ASSERT_NEAR(er->m[k].pearson_r, r, 1e-12);
        ASSERT_NEAR(pearson(x, y, er->frames), r, 1e-4);
        assert_true(fabs(r) <= 1);
        sqlite3_finalize(st);
        free(x);
        free(y);
    }
    /* synth's EMG is an affine image of the model's tension (synth_emg.h), so the right
     * channel follows the model's triceps moment (0.975 for this seed; the carrier's sampling
     * error and the Marras length and velocity factors keep it below 1) and a wrong one does
     * not. */
    assert_string_equal(er->m[1].muscle, "triceps");
    const double r_right = er->m[1].pearson_r;
    assert_true(r_right > 0.9);
    explore_emg_free(er);
    explore_emg_opts wrong = {.trial_id = pitch_id, .map = "triceps=Biceps", .gain = NAN};
    assert_int_equal(explore_emg(db, &wrong, &er, &err), PL_OK);
    assert_int_equal(er->nmuscle, 1);
    assert_true(er->m[0].pearson_r < r_right - 0.2);
    explore_emg_free(er);

    /* A calibration to the EMG-based moments stores a set fitted to that target. */
    explore_calibrate_opts co = {.trial_id = pitch_id, .name = "emgfit", .target_emg = 1, .muscles = "biceps",
                           .map = "biceps=Biceps", .rtol = NAN, .atol = NAN};
    explore_calibrate_result *cr = NULL;
    int crc = explore_calibrate(db, &co, &cr, &err);
    if (crc)
        print_error("calibrate --target emg: %s\n", err.msg);
    assert_int_equal(crc, PL_OK);
    assert_true(cr->cost <= cr->initial_cost);
    free(cr);
    assert_int_equal(q_int(db, "SELECT count(*) FROM muscle_param_set WHERE name = 'emgfit' AND target = 'emg'"), 1);

    /* Bad input: nothing more stored. */
    eo.window = 1000000;
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_EUSAGE);
    assert_non_null(strstr(err.msg, "longer than"));
    eo.window = 0;
    eo.map = "biceps=EMG9";
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_ENOTFOUND);
    assert_non_null(strstr(err.msg, "EMG9"));
    eo.map = "elbow=Biceps";
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_EUSAGE);
    eo.map = "biceps";
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_EUSAGE);
    eo.map = NULL;
    eo.mvc_trial_id = model_id; /* a trial without EMG channels */
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_ENOTFOUND);
    eo.mvc_trial_id = 999;
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_ENOTFOUND);
    eo.mvc_trial_id = 0;
    eo.gain = -1;
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_EUSAGE);
    eo.gain = NAN;
    exec(db, "UPDATE model_param SET value = 0 WHERE name = 'emg_length_gamma'");
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_EDATA); /* fails with series allocated */
    assert_non_null(strstr(err.msg, "EMG moment of biceps"));
    exec(db, "UPDATE model_param SET value = 0.45 WHERE name = 'emg_length_gamma'");
    eo.trial_id = 999;
    assert_int_equal(explore_emg(db, &eo, &er, &err), PL_ENOTFOUND);
    assert_null(er);
    assert_int_equal(q_int(db, "SELECT count(*) FROM emg_result"), 4);
    size_t a, bb;
    pl_err e2;
    assert_int_equal(explore_parse_frames("3:9", &a, &bb, &e2), PL_OK);
    assert_true(a == 3 && bb == 9);
    assert_int_equal(explore_parse_frames("9:3", &a, &bb, &e2), PL_EUSAGE);
    assert_int_equal(explore_parse_frames("3", &a, &bb, &e2), PL_EUSAGE);
    assert_int_equal(explore_parse_frames("a:4", &a, &bb, &e2), PL_EUSAGE);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_whatif_body_mass),     cmocka_unit_test(test_whatif_stiffness),
        cmocka_unit_test(test_whatif_angle_velocity), cmocka_unit_test(test_whatif_bad),
        cmocka_unit_test(test_simulate_calibrate_compute), cmocka_unit_test(test_calibrate_switch),
        cmocka_unit_test(test_simulate_bad),
        cmocka_unit_test(test_emg),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
