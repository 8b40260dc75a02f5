/* test_compute_dyn.c - the dynamics stage through a database (src/compute/compute_dyn.h; MODEL.md 3-5).
 *
 * Most tests write the stage's inputs straight into the tables the kinematics stage fills
 * (trial_kinematics with the trial-mean landmarks, trial_event) and the import tables it
 * reads (pitcher, anthropometrics, session, trial; never marker), so each input is exactly
 * known: a static arm held horizontal
 * (closed form: the GH abduction moment is the sum of m g d over the distal bodies, the
 * trunk base carries the whole weight) and a pitch whose coordinates are sums of sines with
 * exact derivatives.  test_end_to_end_static runs the whole chain instead: a C3D file from
 * the writer, import, the kinematics stage, this stage, against the same closed form.
 * Expected values come from the closed forms, from MODEL.md's Clauser fractions, or from the
 * stored full-rate BLOBs read back by the test (the pitch cycle's points fall on whole
 * frames, so each cycle value is a frame value). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "c3d_write.h"
#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "loads_reference.h"
#include "testutil.h"

#define NQ 13
#define NM 5
#define RATE 250.0
#define NB 130                 /* frames of the pitch */
#define NA 20                  /* frames of the static trial */
#define FC 10
#define MER 60
#define BR 75
#define MIR 110
#define NULL_FRAME 3           /* a frame of the pitch without kinematics */
#define MASS1 84.37
#define G 9.81

static const double Ls[8] = {0.4461, 0.1693, 0.0452, 0.3117, 0.2691, 0.0347, 0.1893, 0.0347};
static const double O[3] = {0.5, 0.2, 1.1};               /* trunk origin in the lab */
static const double GH[3] = {0.0213, -0.1874, 0.4461};    /* GHJC in the trunk frame */

/* Compares doubles (cmocka 1.1.5's float macro converts to float). */
#define ASSERT_NEAR(a, b, tol)                                                                 \
    do {                                                                                       \
        double a_ = (a), b_ = (b), t_ = (tol);                                                 \
        if (!(fabs(a_ - b_) <= t_)) {                                                          \
            print_error("%s = %.15g, expected %s = %.15g (tolerance %g) at %s:%d\n", #a, a_, #b, \
                        b_, t_, __FILE__, __LINE__);                                           \
            fail();                                                                            \
        }                                                                                      \
    } while (0)

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_compute_dyn");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

/* ---- SQL helpers ------------------------------------------------------------------------- */

static void exec(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        print_error("SQL failed: %s\n%s\n", msg ? msg : "?", sql);
        sqlite3_free(msg);
        fail();
    }
}

static sqlite3_stmt *prep(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK) {
        print_error("prepare failed: %s\n%s\n", sqlite3_errmsg(db), sql);
        fail();
    }
    return st;
}

static long long q_int(sqlite3 *db, const char *fmt, ...)
{
    char sql[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sql, sizeof sql, fmt, ap);
    va_end(ap);
    sqlite3_stmt *st = prep(db, sql);
    long long v = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -999;
    sqlite3_finalize(st);
    return v;
}

static double q_dbl(sqlite3 *db, const char *fmt, ...)
{
    char sql[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sql, sizeof sql, fmt, ap);
    va_end(ap);
    sqlite3_stmt *st = prep(db, sql);
    double v = NAN;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL)
        v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

static char *q_text(sqlite3 *db, const char *fmt, ...)
{
    char sql[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sql, sizeof sql, fmt, ap);
    va_end(ap);
    sqlite3_stmt *st = prep(db, sql);
    char *v = NULL;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL)
        v = strdup((const char *)sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    return v;
}

/* A stored series of trial_dynamics as doubles (*n values); NULL when SQL NULL.  The series
 * are on a grid of at most 2^-16 of each column's largest magnitude (blob.h), so a comparison
 * with a value kept as a double (event rows, closed forms) allows grid_tol; a Newton-Euler
 * series is read with its Lagrangian reference. */
static double *q_blob(sqlite3 *db, const char *col, long long trial, const char *model, size_t *n)
{
    char sql[400];
    snprintf(sql, sizeof sql, "SELECT d.%s, r.%s FROM trial_dynamics d LEFT JOIN trial_dynamics r ON r.trial_id = "
             "d.trial_id AND r.model = 'lagrange' WHERE d.trial_id = %lld AND d.model = '%s'", col, col, trial, model);
    sqlite3_stmt *st = prep(db, sql);
    double *v = NULL;
    *n = 0;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) == SQLITE_BLOB) {
        const unsigned char *b = sqlite3_column_blob(st, 0);
        size_t bytes = (size_t)sqlite3_column_bytes(st, 0);
        *n = blob_count(b, bytes, 8);
        assert_true(*n != (size_t)-1);
        v = malloc((*n ? *n : 1) * sizeof *v);
        assert_non_null(v);
        assert_int_equal(blob_decode_ref(b, bytes, sqlite3_column_blob(st, 1), (size_t)sqlite3_column_bytes(st, 1), *n,
                                         v),
                         BLOB_OK);
    }
    sqlite3_finalize(st);
    return v;
}

/* The rounding bound of column c of a stored series v (n values, cols per frame): 2^-17 of
 * the column's largest magnitude (blob.h), plus a little for the closed forms' own rounding. */
static double grid_tol(const double *v, size_t n, size_t cols, size_t c)
{
    double m = 0;
    for (size_t i = c; i < n; i += cols)
        if (isfinite(v[i]))
            m = fmax(m, fabs(v[i]));
    return 7.63e-6 * m + 1e-12;
}

/* The same bound for every column of v at once: 2^-17 of its largest magnitude. */
static double grid_all(const double *v, size_t n)
{
    return grid_tol(v, n, 1, 0);
}

static void bind_doubles(sqlite3_stmt *st, int idx, const double *v, size_t n)
{
    unsigned char *b = malloc(8 * n);
    assert_non_null(b);
    for (size_t i = 0; i < n; i++) {
        uint64_t u;
        memcpy(&u, &v[i], sizeof u);
        for (int k = 0; k < 8; k++, u >>= 8)
            b[8 * i + (size_t)k] = (unsigned char)(u & 0xff);
    }
    assert_int_equal(sqlite3_bind_blob(st, idx, b, (int)(8 * n), SQLITE_TRANSIENT), SQLITE_OK);
    free(b);
}

/* muscle_q as 005_dynamics.sql documents it: per frame 11 values, biceps and triceps on
 * elbow_flexion (9), then deltoid, pectoralis_major, infraspinatus on coordinates 6, 7, 8.
 * Returns muscle k's generalized force on coordinate c at frame i (0 off its span). */
static double mq_at(const double *mq, size_t i, int k, int c)
{
    if (k < 2)
        return c == 9 ? mq[i * 11 + (size_t)k] : 0.0;
    return c >= 6 && c <= 8 ? mq[i * 11 + 2 + 3 * (size_t)(k - 2) + (size_t)(c - 6)] : 0.0;
}

/* ---- building the inputs ------------------------------------------------------------------ */

static sqlite3 *fresh_db(const char *name)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    unlink(path);
    sqlite3 *db = NULL;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    return db;
}

/* Two pitchers: P01 (right-handed, MASS1 kg) and P02 (a height but no mass), one session each
 * throwing along +X. */
static void add_people(sqlite3 *db)
{
    exec(db, "INSERT INTO pitcher (id, code, throws) VALUES (1, 'P01', 'R'), (2, 'P02', 'R');"
             "INSERT INTO anthropometrics (pitcher_id, measured_on, height_m, mass_kg, source) VALUES "
             "(1, '2026-01-05', 1.88, 84.37, 'subjects.csv'), (2, '2026-01-05', 1.91, NULL, 'subjects.csv');"
             "INSERT INTO session (id, pitcher_id, date) VALUES (1, 1, '2026-01-05'), (2, 2, '2026-01-05');");
}

/* The trial-mean landmarks the kinematics store (016_kin_landmarks.sql) for the static
 * geometry: the trunk frame is the lab frame moved to O, so RSAC, CLAV and RSAA in T are
 * these; the GHJC is GH.  The dynamics read them, never a marker (no test writes one). */
static const double RSAC_T[3] = {-0.0112, -0.1955, 0.4893}, CLAV_T[3] = {0.1, 0, 0.2},
                    RSAA_T[3] = {-0.0396, -0.1768, 0.4905};

enum { XF_NONE, XF_ROT90 };

/* A lab point as a session throwing along +Y records it: turned +90 deg about the vertical. */
static void transform(int xf, double p[3])
{
    if (xf == XF_ROT90) {
        double x = p[0];
        p[0] = -p[1];
        p[1] = x;
    }
}

/* The pitch's coordinates: q_c = a + b sin(w t + ph), exact derivatives. */
static void pitch_state(size_t i, double q[NQ], double qd[NQ], double qdd[NQ])
{
    static const double a[NQ] = {0.41, 0.23, 1.07, 0.18, 0.09, -0.62, 1.43, 0.21, -0.55, 1.12, 0.13, 0.05, 0.37};
    static const double b[NQ] = {0.63, 0.11, 0.05, 0.32, 0.17, 1.24, 0.27, 0.43, 1.61, 0.71, 0.44, 0.19, 0.58};
    static const double w[NQ] = {7.3, 5.1, 9.7, 11.2, 8.4, 14.9, 12.6, 10.3, 24.7, 19.8, 21.3, 16.1, 18.5};
    static const double ph[NQ] = {0.3, 1.1, -0.7, 0.2, 2.1, -1.3, 0.8, -0.4, 1.7, -2.2, 0.5, 1.9, -0.9};
    double t = (double)i / RATE;
    for (int c = 0; c < NQ; c++) {
        double s = sin(w[c] * t + ph[c]), co = cos(w[c] * t + ph[c]);
        q[c] = a[c] + b[c] * s;
        qd[c] = b[c] * w[c] * co;
        qdd[c] = -b[c] * w[c] * w[c] * s;
    }
}

static void static_state(double q[NQ], double qd[NQ], double qdd[NQ])
{
    memset(q, 0, NQ * sizeof *q);
    memset(qd, 0, NQ * sizeof *qd);
    memset(qdd, 0, NQ * sizeof *qdd);
    memcpy(q, O, 3 * sizeof *q);
    q[6] = M_PI / 2; /* GH abduction 90 deg: the arm horizontal, lateral */
}

/* A trial with its kinematics: kind 'static' (NA frames, the static arm) or 'pitch' (NB
 * frames, sines, events at FC/MER/BR/MIR, NULL_FRAME without kinematics). */
static void add_trial_only(sqlite3 *db, long long id, long long session, const char *kind, int mirrored, int xf);

/* The kinematics' note of a trial whose frames gave no landmarks (kin/trial.c's text). */
#define NO_LANDMARKS "no frame with valid kinematics and the trunk, shoulder and elbow markers: the trial-mean GHJC " \
                     "and muscle origins cannot be placed"

/* no_landmarks: the kinematics found no frame to place the landmarks (they are NULL, the
 * note says why). */
static void add_trial(sqlite3 *db, long long id, long long session, const char *kind, int no_landmarks)
{
    add_trial_only(db, id, session, kind, 0, XF_NONE);
    if (no_landmarks) {
        char sql[512];
        snprintf(sql, sizeof sql, "UPDATE trial_kinematics SET rsac_trunk_x_m = NULL, rsac_trunk_y_m = NULL, "
                 "rsac_trunk_z_m = NULL, clav_trunk_x_m = NULL, clav_trunk_y_m = NULL, clav_trunk_z_m = NULL, "
                 "rsaa_trunk_x_m = NULL, rsaa_trunk_y_m = NULL, rsaa_trunk_z_m = NULL, landmark_note = '%s' "
                 "WHERE trial_id = %lld", NO_LANDMARKS, id);
        exec(db, sql);
    }
}

/* The trial row, its kinematics (mirrored flag as given; the trunk origin transformed by
 * xf, the angles, measured in the heading frame, as they are), the landmarks in T and
 * events. */
static void add_trial_only(sqlite3 *db, long long id, long long session, const char *kind, int mirrored, int xf)
{
    int pitch = !strcmp(kind, "pitch");
    size_t n = pitch ? NB : NA;
    char sql[512];
    snprintf(sql, sizeof sql,
             "INSERT INTO trial (id, session_id, path, content_hash, bytes, point_rate, frames, kind, n_markers, "
             "n_analog, imported_at, pitchlab_version) VALUES (%lld, %lld, '/data/t%lld.c3d', 'h%lld', 1000, %g, %zu, "
             "'%s', 8, 0, '2026-01-05T10:00:00Z', 'test')",
             id, session, id, id, RATE, n, kind);
    exec(db, sql);
    double *q = malloc(n * NQ * sizeof *q), *qd = malloc(n * NQ * sizeof *qd), *qdd = malloc(n * NQ * sizeof *qdd);
    unsigned char *valid = malloc(n);
    assert_true(q && qd && qdd && valid);
    for (size_t i = 0; i < n; i++) {
        if (pitch)
            pitch_state(i, &q[i * NQ], &qd[i * NQ], &qdd[i * NQ]);
        else
            static_state(&q[i * NQ], &qd[i * NQ], &qdd[i * NQ]);
        if (xf == XF_ROT90) {
            transform(xf, &q[i * NQ]);
            transform(xf, &qd[i * NQ]);
            transform(xf, &qdd[i * NQ]);
        }
        valid[i] = 1;
    }
    if (pitch) {
        for (int c = 0; c < NQ; c++)
            q[NULL_FRAME * NQ + c] = qd[NULL_FRAME * NQ + c] = qdd[NULL_FRAME * NQ + c] = NAN;
        valid[NULL_FRAME] = 0;
    }
    sqlite3_stmt *st = prep(db, "INSERT INTO trial_kinematics (trial_id, status, events_status, frames, rate_hz, "
                                "filter_cutoff_hz, filter_order, max_gap, deriv_method, cycle_registration, L1_m, L2_m, "
                                "L3_m, L4_m, L5_m, L6_m, L7_m, L8_m, q, qd, qdd, valid, input_hash, param_hash, "
                                "pitchlab_version, computed_at, mirrored, ghjc_trunk_x_m, ghjc_trunk_y_m, ghjc_trunk_z_m, "
                                "rsac_trunk_x_m, rsac_trunk_y_m, rsac_trunk_z_m, clav_trunk_x_m, clav_trunk_y_m, "
                                "clav_trunk_z_m, rsaa_trunk_x_m, rsaa_trunk_y_m, rsaa_trunk_z_m, landmark_note) "
                                "VALUES (?1, 'ok', ?2, ?3, ?4, 15, 4, 10, "
                                "'central', 'linear', ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, 'p', "
                                "'test', '2026-01-05T10:00:00Z', ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, "
                                "?29, ?30, 'markers')");
    sqlite3_bind_int64(st, 1, id);
    sqlite3_bind_text(st, 2, pitch ? "ok" : "not_pitch", -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, (long long)n);
    sqlite3_bind_double(st, 4, RATE);
    for (int k = 0; k < 8; k++)
        sqlite3_bind_double(st, 5 + k, Ls[k]);
    bind_doubles(st, 13, q, n * NQ);
    bind_doubles(st, 14, qd, n * NQ);
    bind_doubles(st, 15, qdd, n * NQ);
    sqlite3_bind_blob(st, 16, valid, (int)n, SQLITE_TRANSIENT);
    char kh[32];
    snprintf(kh, sizeof kh, "kin%lld", id);
    sqlite3_bind_text(st, 17, kh, -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(st, 18, mirrored);
    const double *lm[4] = {GH, RSAC_T, CLAV_T, RSAA_T};
    for (int k = 0; k < 4; k++)
        for (int c = 0; c < 3; c++)
            sqlite3_bind_double(st, 19 + 3 * k + c, lm[k][c]);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    free(q);
    free(qd);
    free(qdd);
    free(valid);
    if (pitch) {
        snprintf(sql, sizeof sql,
                 "INSERT INTO trial_event (trial_id, event, frame, time_s, pct, method) VALUES "
                 "(%lld, 'FC', %d, %g, 0, 'force_plate'), (%lld, 'MER', %d, %g, %g, 'angle_extremum'), "
                 "(%lld, 'BR', %d, %g, %g, 'ball_markers'), (%lld, 'MIR', %d, %g, 100, 'angle_extremum')",
                 id, FC, FC / RATE, id, MER, MER / RATE, 100.0 * (MER - FC) / (MIR - FC), id, BR, BR / RATE,
                 100.0 * (BR - FC) / (MIR - FC), id, MIR, MIR / RATE);
        exec(db, sql);
    }
}

static int run(sqlite3 *db, int models, compute_dyn_stats *st, FILE *msg)
{
    compute_dyn_options o = {.models = models, .msg = msg};
    pl_err err;
    pl_clear(&err);
    int rc = compute_dyn_run(db, &o, st, &err);
    if (rc && rc != PL_EPARTIAL)
        print_message("compute_dyn_run: %s\n", err.msg);
    return rc;
}

/* ---- tests ----------------------------------------------------------------------------------- */

/* The static arm: GH abduction moment = g (m_u L4/2 + m_f (L4 + L5/2) + m_h (L4 + L5 + L7/2))
 * with Clauser's fractions (MODEL.md 4), the other arm moments zero (their axes are vertical
 * or along the arm), the trunk base's vertical force the whole weight; both models. */
static void test_static_closed_form(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("static.db");
    add_people(db);
    add_trial(db, 1, 1, "static", 0);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.trials, 2);
    assert_int_equal(st.computed, 2);
    assert_int_equal(st.no_cycle, 2);
    const double mu = 0.0263 * MASS1, mf = 0.0161 * MASS1, mh = 0.0065 * MASS1, mt = 0.5070 * MASS1;
    const double L4 = Ls[3], L5 = Ls[4], L7 = Ls[6];
    const double abd = G * (mu * L4 / 2 + mf * (L4 + L5 / 2) + mh * (L4 + L5 + L7 / 2));
    const double weight = G * (mt + mu + mf + mh);
    static const char *const models[2] = {"lagrange", "newton"};
    for (int m = 0; m < 2; m++) {
        size_t n;
        double *net = q_blob(db, "net", 1, models[m], &n);
        assert_non_null(net);
        assert_int_equal(n, NA * NQ);
        for (size_t i = 0; i < NA; i++) {
            const double *Q = &net[i * NQ];
            ASSERT_NEAR(Q[6], abd, grid_tol(net, n, NQ, 6)); /* on the stored grid (blob.h) */
            ASSERT_NEAR(Q[7], 0.0, 1e-9);
            ASSERT_NEAR(Q[8], 0.0, 1e-9);
            ASSERT_NEAR(Q[9], 0.0, 1e-9);
            ASSERT_NEAR(Q[2], weight, grid_tol(net, n, NQ, 2));
            ASSERT_NEAR(Q[0], 0.0, 1e-9);
            ASSERT_NEAR(Q[1], 0.0, 1e-9);
        }
        free(net);
        /* The stored bodies: Clauser masses, the kinematics' lengths, the kinematics' GHJC
         * and no ball (not a pitch). */
        char *where = NULL;
        ASSERT_NEAR(q_dbl(db, "SELECT mass_upper_arm_kg FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'",
                          models[m]), mu, 1e-12);
        ASSERT_NEAR(q_dbl(db, "SELECT body_mass_kg FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'",
                          models[m]), MASS1, 0);
        ASSERT_NEAR(q_dbl(db, "SELECT L7_m FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'", models[m]),
                    L7, 0);
        static const char *const gc[3] = {"ghjc_x_m", "ghjc_y_m", "ghjc_z_m"};
        for (int k = 0; k < 3; k++)
            ASSERT_NEAR(q_dbl(db, "SELECT %s FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'", gc[k],
                              models[m]), GH[k], 2e-7);
        assert_int_equal(q_int(db, "SELECT ball FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'", models[m]), 0);
        where = q_text(db, "SELECT body_mass_source FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'",
                       models[m]);
        assert_non_null(where);
        assert_non_null(strstr(where, "subjects.csv"));
        free(where);
        assert_int_equal(q_int(db, "SELECT frames_null FROM trial_dynamics WHERE trial_id = 1 AND model = '%s'",
                               models[m]), 0);
    }
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_moment"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM moment_summary"), 0);
    db_close(db);
}

/* Lagrange = Newton-Euler (ball off) on every frame; drive = net - sum of muscles; the NULL
 * frame; pitch-cycle rows, event rows and moment_summary against the full-rate BLOBs. */
static void test_pitch(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("pitch.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    exec(db, "UPDATE model_param SET value = 0 WHERE name = 'ball_mass_newton'");
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 2);
    assert_int_equal(st.no_cycle, 0);
    assert_int_equal(st.frames, 2 * NB);
    assert_int_equal(st.frames_null, 2);
    assert_int_equal(st.check_flagged, 0);
    assert_true(st.check_max_rel_diff <= 1e-9);
    size_t n1, n2, n3, n4;
    double *nl = q_blob(db, "net", 2, "lagrange", &n1), *nn = q_blob(db, "net", 2, "newton", &n2);
    double *dl = q_blob(db, "drive", 2, "lagrange", &n3), *ml = q_blob(db, "muscle_q", 2, "lagrange", &n4);
    assert_true(nl && nn && dl && ml);
    assert_int_equal(n1, NB * NQ);
    assert_int_equal(n2, NB * NQ);
    assert_int_equal(n3, NB * NQ);
    assert_int_equal(n4, NB * 11);
    for (size_t i = 0; i < NB; i++) {
        if (i == NULL_FRAME) {
            for (int c = 0; c < NQ; c++)
                assert_true(isnan(nl[i * NQ + c]) && isnan(nn[i * NQ + c]) && isnan(dl[i * NQ + c]));
            continue;
        }
        double big = 0;
        for (int c = 0; c < NQ; c++)
            big = fmax(big, fabs(nn[i * NQ + c]));
        for (int c = 0; c < NQ; c++) {
            double a = nl[i * NQ + c], b = nn[i * NQ + c];
            assert_true(isfinite(a));
            /* The two models agree to 1e-9 in memory (check_max_rel_diff); stored, each value is
             * on its column's grid (the Newton-Euler row on the Lagrangian one), and drive and
             * the muscle terms each on theirs. */
            (void)big;
            ASSERT_NEAR(a, b, 2 * grid_tol(nl, n1, NQ, (size_t)c));
            double sm = 0, mag = fabs(a);
            for (int k = 0; k < NM; k++) {
                sm += mq_at(ml, i, k, c);
                mag += fabs(mq_at(ml, i, k, c));
            }
            (void)mag;
            ASSERT_NEAR(dl[i * NQ + c], a - sm, grid_all(dl, n3) + grid_all(nl, n1) + NM * grid_all(ml, n4));
        }
    }
    char *why = q_text(db, "SELECT null_reason FROM trial_dynamics WHERE trial_id = 2 AND model = 'lagrange'");
    assert_non_null(why);
    assert_non_null(strstr(why, "1 frames without kinematics"));
    free(why);

    /* cycle_moment point j sits exactly on frame FC + j (MIR - FC = 100 frames, 101 points). */
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_moment WHERE trial_id = 2"), 2 * 101);
    static const int coords[4] = {6, 7, 8, 9};
    static const char *const cnames[4] = {"gh_abduction", "gh_horizontal_abduction", "gh_rotation", "elbow_flexion"};
    static const char *const mnames[NM] = {"biceps", "triceps", "deltoid", "pectoralis_major", "infraspinatus"};
    for (int j = 0; j <= 100; j += 7) {
        size_t i = (size_t)(FC + j);
        for (int c = 0; c < 4; c++) {
            double v = q_dbl(db, "SELECT %s_net_nm FROM cycle_moment WHERE trial_id = 2 AND model = 'lagrange' "
                                 "AND point = %d", cnames[c], j);
            ASSERT_NEAR(v, nl[i * NQ + (size_t)coords[c]], 2 * grid_tol(nl, n1, NQ, (size_t)coords[c]));
            v = q_dbl(db, "SELECT %s_drive_nm FROM cycle_moment WHERE trial_id = 2 AND model = 'newton' AND point = %d",
                      cnames[c], j);
            double sm = 0, mag = fabs(nn[i * NQ + (size_t)coords[c]]);
            for (int k = 0; k < NM; k++) {
                sm += mq_at(ml, i, k, coords[c]);
                mag += fabs(mq_at(ml, i, k, coords[c]));
            }
            (void)mag; /* the cycle's drive on its grid, the BLOBs' values on theirs */
            ASSERT_NEAR(v, nn[i * NQ + (size_t)coords[c]] - sm, 2 * (grid_all(dl, n3) + grid_all(nl, n1)) + NM * grid_all(ml, n4));
            for (int k = 0; k < NM; k++) {
                int spans = k < 2 ? c == 3 : c < 3;
                v = q_dbl(db, "SELECT %s_%s_nm FROM cycle_moment WHERE trial_id = 2 AND model = 'lagrange' "
                              "AND point = %d", cnames[c], mnames[k], j);
                if (spans)
                    ASSERT_NEAR(v, mq_at(ml, i, k, coords[c]), 2 * grid_all(ml, n4));
                else
                    assert_true(isnan(v)); /* SQL NULL */
            }
        }
        ASSERT_NEAR(q_dbl(db, "SELECT pct FROM cycle_moment WHERE trial_id = 2 AND model = 'lagrange' AND point = %d",
                          j), (double)j, 1e-12);
    }

    /* moment_summary: peaks over frames FC..MIR of the BLOBs, with their percent. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM moment_summary WHERE trial_id = 2"), 2);
    double ir = -INFINITY, ext = -INFINITY, tri = 0;
    int ir_at = -1, ext_at = -1, tri_at = -1;
    for (int j = 0; j <= 100; j++) {
        size_t i = (size_t)(FC + j);
        if (nl[i * NQ + 8] > ir) {
            ir = nl[i * NQ + 8];
            ir_at = j;
        }
        if (-nl[i * NQ + 9] > ext) {
            ext = -nl[i * NQ + 9];
            ext_at = j;
        }
        double t = mq_at(ml, i, 1, 9);
        if (fabs(t) > fabs(tri)) {
            tri = t;
            tri_at = j;
        }
    }
    const char *w = "FROM moment_summary WHERE trial_id = 2 AND model = 'lagrange'";
    ASSERT_NEAR(q_dbl(db, "SELECT peak_gh_ir_net_nm %s", w), ir, grid_all(nl, n1));
    ASSERT_NEAR(q_dbl(db, "SELECT peak_gh_ir_net_pct %s", w), ir_at, 1e-12);
    ASSERT_NEAR(q_dbl(db, "SELECT peak_elbow_extension_net_nm %s", w), ext, grid_all(nl, n1));
    ASSERT_NEAR(q_dbl(db, "SELECT peak_elbow_extension_net_pct %s", w), ext_at, 1e-12);
    ASSERT_NEAR(q_dbl(db, "SELECT peak_triceps_elbow_flexion_nm %s", w), tri, grid_all(ml, n4));
    ASSERT_NEAR(q_dbl(db, "SELECT peak_triceps_elbow_flexion_pct %s", w), tri_at, 1e-12);
    ASSERT_NEAR(q_dbl(db, "SELECT gh_rotation_net_nm_at_mer %s", w), nl[MER * NQ + 8], grid_all(nl, n1));
    ASSERT_NEAR(q_dbl(db, "SELECT elbow_flexion_net_nm_at_br %s", w), nl[BR * NQ + 9], grid_all(nl, n1));
    ASSERT_NEAR(q_dbl(db, "SELECT gh_abduction_net_nm_at_fc %s", w), nl[FC * NQ + 6], grid_all(nl, n1));
    assert_int_equal(q_int(db, "SELECT count(*) FROM event_moment WHERE trial_id = 2"), 8);
    assert_int_equal(q_int(db, "SELECT frame FROM event_moment WHERE trial_id = 2 AND model = 'newton' AND event = 'BR'"),
                     BR);

    /* The export columns hold the same numbers. */
    compute_dyn_columns *ec = NULL;
    pl_err err;
    assert_int_equal(compute_dyn_export_columns(db, 2, "lagrange", &ec, &err), PL_OK);
    assert_int_equal(ec->nframes, NB);
    assert_int_equal(ec->ncol, 10 * 7 + 3 + 15 + 36 + 5);
    assert_string_equal(ec->names[0], "trunk_tilt_net_nm");
    assert_string_equal(ec->names[10], "trunk_tilt_drive_nm");
    assert_string_equal(ec->names[20], "trunk_tilt_biceps_nm");
    assert_string_equal(ec->names[70], "trunk_x_net_n");
    assert_string_equal(ec->names[73], "biceps_length_m");
    assert_string_equal(ec->names[78], "biceps_velocity_mps");
    assert_string_equal(ec->names[87], "infraspinatus_force_n");
    size_t c_gh_rot = 5, c_elb_bi = 20 + 6 * 5 + 0, c_elb_delt = 20 + 6 * 5 + 2, c_abd_delt = 20 + 3 * 5 + 2;
    assert_string_equal(ec->names[c_gh_rot], "gh_rotation_net_nm");
    assert_string_equal(ec->names[c_elb_bi], "elbow_flexion_biceps_nm");
    assert_string_equal(ec->names[c_abd_delt], "gh_abduction_deltoid_nm");
    size_t nf, nlen;
    double *force = q_blob(db, "muscle_force", 2, "lagrange", &nf), *len = q_blob(db, "muscle_length", 2, "lagrange", &nlen);
    assert_true(force && len && nf == NB * NM && nlen == NB * NM);
    for (size_t i = 0; i < NB; i += 13) {
        const double *row = &ec->values[i * ec->ncol];
        if (i == NULL_FRAME)
            continue;
        ASSERT_NEAR(row[c_gh_rot], nl[i * NQ + 8], 0);
        ASSERT_NEAR(row[70], nl[i * NQ + 0], 0);
        ASSERT_NEAR(row[c_elb_bi], mq_at(ml, i, 0, 9), 0);
        ASSERT_NEAR(row[c_abd_delt], mq_at(ml, i, 2, 6), 0);
        assert_true(isnan(row[c_elb_delt]));
        ASSERT_NEAR(row[73 + 3], len[i * NM + 3], 0);
        ASSERT_NEAR(row[83 + 4], force[i * NM + 4], 0);
        assert_true(len[i * NM + 0] > 0.2 && len[i * NM + 0] < 0.5);
    }
    for (size_t c = 0; c < ec->ncol; c++)
        assert_true(isnan(ec->values[NULL_FRAME * ec->ncol + c]));
    compute_dyn_columns_free(ec);
    free(force);
    free(len);
    free(nl);
    free(nn);
    free(dl);
    free(ml);
    db_close(db);
}

/* Body-mass scaling exact, skip when unchanged, recompute after a parameter change. */
static void test_mass_scaling_and_skip(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("scale.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 1);
    size_t n;
    double *net1 = q_blob(db, "net", 2, "lagrange", &n), *drive1 = q_blob(db, "drive", 2, "lagrange", &n);
    char *hash1 = q_text(db, "SELECT input_hash FROM trial_dynamics WHERE trial_id = 2");

    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.trials, 1);
    assert_int_equal(st.unchanged, 1);
    assert_int_equal(st.computed, 0);
    /* Re-importing the same anthropometrics (a new row id) changes nothing either. */
    exec(db, "DELETE FROM anthropometrics WHERE pitcher_id = 1;"
             "INSERT INTO anthropometrics (pitcher_id, measured_on, height_m, mass_kg, source) VALUES "
             "(1, '2026-01-05', 1.88, 84.37, 'subjects.csv')");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.unchanged, 1);

    const double f = 1.3713;
    exec(db, "UPDATE anthropometrics SET mass_kg = 84.37 * 1.3713 WHERE pitcher_id = 1");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 1);
    double *net2 = q_blob(db, "net", 2, "lagrange", &n);
    for (size_t i = 0; i < NB; i++) {
        if (i == NULL_FRAME)
            continue;
        /* Exact up to the two series' grids (blob.h), each relative to its column's scale. */
        for (size_t c = 0; c < NQ; c++)
            ASSERT_NEAR(net2[i * NQ + c], f * net1[i * NQ + c],
                        grid_tol(net2, n, NQ, c) + f * grid_tol(net1, n, NQ, c));
    }
    char *hash2 = q_text(db, "SELECT input_hash FROM trial_dynamics WHERE trial_id = 2");
    assert_string_not_equal(hash1, hash2);

    /* `param set` of a muscle constant: recomputed, the muscles (so drive) change, net not. */
    exec(db, "UPDATE model_param SET value = 41.5, changed_at = '2026-01-06T00:00:00Z' "
             "WHERE name = 'muscle_stress_n_per_cm2'");
    exec(db, "UPDATE anthropometrics SET mass_kg = 84.37 WHERE pitcher_id = 1");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 1);
    assert_int_equal(st.unchanged, 0);
    double *net3 = q_blob(db, "net", 2, "lagrange", &n), *drive3 = q_blob(db, "drive", 2, "lagrange", &n);
    int drive_changed = 0;
    for (size_t i = 0; i < NB * NQ; i++) {
        if (i / NQ == NULL_FRAME)
            continue;
        ASSERT_NEAR(net3[i], net1[i], 1e-12 * fabs(net1[i]));
        drive_changed |= fabs(drive3[i] - drive1[i]) > 1e-6 * (1 + fabs(drive1[i]));
    }
    assert_true(drive_changed);
    /* force recomputes what is unchanged, on the calling thread alone the same numbers */
    compute_dyn_options o = {.models = COMPUTE_DYN_LAGRANGE, .force = 1, .trial_id = 2, .jobs = 1};
    pl_err err;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_OK);
    assert_int_equal(st.computed, 1);
    double *net4 = q_blob(db, "net", 2, "lagrange", &n);
    assert_memory_equal(net4, net3, n * sizeof *net4);
    free(net4);
    free(hash1);
    free(hash2);
    free(net1);
    free(net2);
    free(net3);
    free(drive1);
    free(drive3);
    db_close(db);
}

/* A pitcher without a mass: that pitcher's trials fail with a clear reason and nothing but
 * the failed row is written; the other pitcher's trial computes. */
static void test_no_mass(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("nomass.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    add_trial(db, 3, 2, "pitch", 0);
    add_trial(db, 4, 2, "static", 0);
    char *out = NULL;
    size_t outn = 0;
    FILE *msg = open_memstream(&out, &outn);
    assert_non_null(msg);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, msg), PL_EPARTIAL);
    fclose(msg);
    assert_int_equal(st.trials, 6);
    assert_int_equal(st.computed, 2);
    assert_int_equal(st.failed, 4);
    assert_non_null(strstr(out, "pitcher P02 has no body mass"));
    assert_non_null(strstr(out, "trial 3"));
    assert_non_null(strstr(out, "trial 4"));
    free(out);
    for (long long t = 3; t <= 4; t++) {
        assert_int_equal(q_int(db, "SELECT count(*) FROM trial_dynamics WHERE trial_id = %lld AND status = 'failed' "
                                   "AND net IS NULL AND drive IS NULL AND muscle_q IS NULL AND muscle_force IS NULL "
                                   "AND body_mass_kg IS NULL", t), 2);
        assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_moment WHERE trial_id = %lld", t), 0);
        assert_int_equal(q_int(db, "SELECT count(*) FROM event_moment WHERE trial_id = %lld", t), 0);
        char *why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = %lld AND model = 'newton'", t);
        assert_non_null(why);
        assert_non_null(strstr(why, "no body mass in anthropometrics"));
        free(why);
    }
    assert_int_equal(q_int(db, "SELECT count(*) FROM moment_summary"), 2);
    /* The export refuses the failed pair, naming the reason. */
    compute_dyn_columns *ec = (compute_dyn_columns *)1;
    pl_err err;
    assert_int_equal(compute_dyn_export_columns(db, 3, "newton", &ec, &err), PL_EDATA);
    assert_null(ec);
    assert_non_null(strstr(err.msg, "no body mass"));
    /* Giving P02 a mass lets the trials compute (the input hash includes the mass). */
    exec(db, "UPDATE anthropometrics SET mass_kg = 91.2 WHERE pitcher_id = 2");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 4);
    assert_int_equal(st.unchanged, 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial_dynamics WHERE status = 'ok'"), 6);
    db_close(db);
}

/* The ball (newton default on): carried until ball release, then the hand is empty, so
 * frames from BR on equal the ball-less Newton-Euler result and earlier ones do not. */
static void test_ball(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("ball.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(q_int(db, "SELECT ball FROM trial_dynamics WHERE trial_id = 2 AND model = 'newton'"), 1);
    assert_int_equal(q_int(db, "SELECT ball_release_frame FROM trial_dynamics WHERE trial_id = 2"), BR);
    ASSERT_NEAR(q_dbl(db, "SELECT ball_mass_kg FROM trial_dynamics WHERE trial_id = 2"), 0.145, 0);
    assert_true(q_dbl(db, "SELECT check_max_rel_diff FROM trial_dynamics WHERE trial_id = 2") <= 1e-9);
    size_t n;
    double *with = q_blob(db, "net", 2, "newton", &n);
    exec(db, "UPDATE model_param SET value = 0 WHERE name = 'ball_mass_newton'");
    assert_int_equal(run(db, COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 1);
    assert_int_equal(q_int(db, "SELECT ball FROM trial_dynamics WHERE trial_id = 2"), 0);
    char *note = q_text(db, "SELECT ball_note FROM trial_dynamics WHERE trial_id = 2");
    assert_non_null(note);
    assert_string_equal(note, "ball_mass_newton = 0");
    free(note);
    double *without = q_blob(db, "net", 2, "newton", &n);
    for (size_t i = 0; i < NB; i++) {
        if (i == NULL_FRAME)
            continue;
        double d = fabs(with[i * NQ + 9] - without[i * NQ + 9]);
        /* After release the same, up to the two series' grids (each set by its own largest
         * value); before it the ball's moment, far above them. */
        double tol = grid_tol(with, n, NQ, 9) + grid_tol(without, n, NQ, 9);
        if (i >= BR)
            ASSERT_NEAR(with[i * NQ + 9], without[i * NQ + 9], tol);
        else
            assert_true(d > tol);
    }
    free(with);
    free(without);
    db_close(db);
}

/* Kinematics without landmarks fail the trial with the kinematics' reason, kinematics stored
 * before there were landmarks fail it asking for a recompute; refused parameters and
 * arguments. */
static void test_errors(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("errors.db");
    add_people(db);
    add_trial(db, 5, 1, "static", 1);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_EPARTIAL);
    assert_int_equal(st.failed, 1);
    char *why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 5");
    assert_non_null(why);
    assert_string_equal(why, NO_LANDMARKS);
    free(why);
    exec(db, "UPDATE trial_kinematics SET landmark_note = NULL, input_hash = 'old' WHERE trial_id = 5");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_EPARTIAL);
    why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 5");
    assert_non_null(why);
    assert_non_null(strstr(why, "recompute them"));
    free(why);
    pl_err err;
    compute_dyn_options o = {.models = COMPUTE_DYN_LAGRANGE};
    assert_int_equal(compute_dyn_run(NULL, &o, &st, &err), PL_EUSAGE);
    assert_int_equal(compute_dyn_run(db, NULL, &st, &err), PL_EUSAGE);
    o.models = 4;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EUSAGE);
    o.models = 0; /* lagrange */
    o.trial_id = -3;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EUSAGE);
    o.trial_id = 0;
    o.jobs = -1;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EUSAGE);
    o.jobs = 1000; /* capped, not refused */
    o.trial_id = 77;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_ENOTFOUND);
    assert_non_null(strstr(err.msg, "77"));
    o.trial_id = 0;
    struct { const char *sql, *undo, *needle; } bad[] = {
        {"UPDATE model_param SET value = 2 WHERE name = 'ghjc_path'",
         "UPDATE model_param SET value = 0 WHERE name = 'ghjc_path'", "ghjc_path"},
        {"UPDATE model_param SET text_value = 'winter' WHERE name = 'segment_table'",
         "UPDATE model_param SET text_value = 'clauser' WHERE name = 'segment_table'", "winter"},
        {"UPDATE model_param SET value = 1.5 WHERE name = 'cycle_points'",
         "UPDATE model_param SET value = 101 WHERE name = 'cycle_points'", "cycle_points"},
        {"UPDATE model_param SET value = -8.2 WHERE name = 'muscle_biceps_pcsa_cm2'",
         "UPDATE model_param SET value = 8.2 WHERE name = 'muscle_biceps_pcsa_cm2'", "biceps"},
        {"UPDATE model_param SET value = 2 WHERE name = 'ball_mass_lagrange'",
         "UPDATE model_param SET value = 0 WHERE name = 'ball_mass_lagrange'", "ball_mass_lagrange"},
        {"UPDATE model_param SET value = 0 WHERE name = 'dyn_check_tolerance'",
         "UPDATE model_param SET value = 1e-9 WHERE name = 'dyn_check_tolerance'", "dyn_check_tolerance"},
        {"UPDATE model_param SET value = -1 WHERE name = 'muscle_rest_reference_upper_arm_m'",
         "UPDATE model_param SET value = 0.3 WHERE name = 'muscle_rest_reference_upper_arm_m'", "muscle_rest"},
        {"UPDATE model_param SET value = -9.81 WHERE name = 'gravity'",
         "UPDATE model_param SET value = 9.81 WHERE name = 'gravity'", "gravity"},
        {"UPDATE model_param SET value = -0.1 WHERE name = 'ball_mass_kg'",
         "UPDATE model_param SET value = 0.145 WHERE name = 'ball_mass_kg'", "ball_mass_kg"},
        {"UPDATE model_param SET value = 1.2 WHERE name = 'mass_fraction_hand_clauser'",
         "UPDATE model_param SET value = 0.0065 WHERE name = 'mass_fraction_hand_clauser'", "mass_fraction_hand"},
        {"DELETE FROM model_param WHERE name = 'hill_lengthening_b'",
         "INSERT INTO model_param (name, value, unit, source, description) VALUES ('hill_lengthening_b', 0.17, '1', "
         "'MODEL.md 5', 'restored')", "hill_lengthening_b"},
        {"DELETE FROM model_param WHERE name = 'muscle_deltoid_rest_m'",
         "INSERT INTO model_param (name, value, unit, source, description) VALUES ('muscle_deltoid_rest_m', 0.181, 'm', "
         "'MODEL.md 5', 'restored')", "muscle_deltoid_rest_m"},
        {"UPDATE model_param SET value = NULL, text_value = 'x' WHERE name = 'gravity'",
         "UPDATE model_param SET value = 9.81, text_value = NULL WHERE name = 'gravity'", "gravity"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        exec(db, bad[k].sql);
        pl_clear(&err);
        assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EDATA);
        if (!strstr(err.msg, bad[k].needle)) {
            print_error("message \"%s\" lacks \"%s\"\n", err.msg, bad[k].needle);
            fail();
        }
        exec(db, bad[k].undo);
    }
    /* A trial not linked to a pitcher has no mass either. */
    exec(db, "INSERT INTO trial (id, session_id, path, content_hash, bytes, point_rate, frames, kind, n_markers, "
             "n_analog, imported_at, pitchlab_version) VALUES (6, NULL, '/data/t6.c3d', 'h6', 1, 250, 20, 'static', 8, "
             "0, 'x', 'test')");
    exec(db, "INSERT INTO trial_kinematics (trial_id, status, frames, filter_cutoff_hz, filter_order, max_gap, "
             "deriv_method, cycle_registration, input_hash, param_hash, pitchlab_version, computed_at) "
             "VALUES (6, 'ok', 20, 15, 4, 10, 'central', 'linear', 'k6', 'p', 'test', 'x')");
    o.trial_id = 6;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EPARTIAL);
    why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 6");
    assert_non_null(why);
    assert_non_null(strstr(why, "not linked to a pitcher"));
    free(why);
    /* Damaged kinematics BLOBs (here: none stored) fail the trial, not the batch. */
    exec(db, "UPDATE trial SET session_id = 1 WHERE id = 6");
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EPARTIAL);
    why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 6");
    assert_non_null(why);
    assert_non_null(strstr(why, "segment lengths"));
    free(why);
    exec(db, "UPDATE trial_kinematics SET L1_m = 0.44, L2_m = 0.17, L3_m = 0.045, L4_m = 0.31, L5_m = 0.27, "
             "L6_m = 0.035, L7_m = 0.19, L8_m = 0.035, input_hash = 'k6b' WHERE trial_id = 6");
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EPARTIAL);
    why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 6");
    assert_non_null(why);
    assert_non_null(strstr(why, "kinematics BLOBs"));
    free(why);
    /* Export arguments. */
    compute_dyn_columns *ec = NULL;
    assert_int_equal(compute_dyn_export_columns(db, 5, "euler", &ec, &err), PL_EUSAGE);
    assert_int_equal(compute_dyn_export_columns(db, 5, "newton", &ec, &err), PL_ENOTFOUND);
    assert_int_equal(compute_dyn_export_columns(NULL, 5, "newton", &ec, &err), PL_EUSAGE);
    assert_int_equal(compute_dyn_export_columns(db, 5, "lagrange", NULL, &err), PL_EUSAGE);
    exec(db, "UPDATE trial_dynamics SET status = 'ok', reason = NULL WHERE trial_id = 5");
    assert_int_equal(compute_dyn_export_columns(db, 5, "lagrange", &ec, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "BLOBs"));
    assert_null(ec);
    compute_dyn_columns_free(NULL);
    db_close(db);
}

/* The static arm's GH abduction moment for body mass M (the closed form of
 * test_static_closed_form). */
static double static_abd(double M)
{
    const double mu = 0.0263 * M, mf = 0.0161 * M, mh = 0.0065 * M;
    return G * (mu * Ls[3] / 2 + mf * (Ls[3] + Ls[4] / 2) + mh * (Ls[3] + Ls[4] + Ls[6] / 2));
}

/* A left-hander's kinematics (mirrored, already in the right-arm view) give the right-arm
 * moments; the dynamics read no marker (the database holds none). */
static void test_mirror_and_no_markers(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("mirror.db");
    add_people(db);
    exec(db, "INSERT INTO pitcher (id, code, throws) VALUES (3, 'P03', 'L');"
             "INSERT INTO anthropometrics (pitcher_id, measured_on, mass_kg, source) VALUES (3, '2026-01-05', 77.71, 'lab');"
             "INSERT INTO session (id, pitcher_id, date) VALUES (3, 3, '2026-01-05');");
    add_trial_only(db, 7, 3, "static", 1, XF_NONE);
    add_trial_only(db, 8, 1, "static", 0, XF_NONE);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker"), 0);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 2);
    const long long ids[2] = {7, 8};
    const double mass[2] = {77.71, MASS1};
    static const char *const gc[3] = {"ghjc_x_m", "ghjc_y_m", "ghjc_z_m"};
    for (int t = 0; t < 2; t++) {
        for (int k = 0; k < 3; k++)
            ASSERT_NEAR(q_dbl(db, "SELECT %s FROM trial_dynamics WHERE trial_id = %lld", gc[k], ids[t]), GH[k], 1e-15);
        size_t n;
        double *net = q_blob(db, "net", ids[t], "lagrange", &n);
        assert_non_null(net);
        ASSERT_NEAR(net[5 * NQ + 6], static_abd(mass[t]), grid_tol(net, n, NQ, 6)); /* the stored grid */
        free(net);
    }
    db_close(db);
}

/* Landmark registration (trial_kinematics.cycle_registration) with the events' own
 * percentages maps every point to the same whole frame as linear normalisation. */
static void test_landmark_registration(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("landmark.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    exec(db, "UPDATE trial_kinematics SET cycle_registration = 'landmark'");
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    size_t n;
    double *net = q_blob(db, "net", 2, "lagrange", &n);
    assert_non_null(net);
    for (int j = 0; j <= 100; j += 3) {
        double v = q_dbl(db, "SELECT gh_rotation_net_nm FROM cycle_moment WHERE trial_id = 2 AND point = %d", j);
        ASSERT_NEAR(v, net[(size_t)(FC + j) * NQ + 8], 2 * grid_tol(net, n, NQ, 8));
    }
    free(net);
    db_close(db);
}

/* Frames the engines refuse (a triceps whose ends coincide: L4 equal to its 0.02 m
 * insertion with the elbow straight) and a frame marked invalid give NaN moments, counted
 * with both reasons; the trial itself is stored. */
static void test_refused_frames(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("refused.db");
    add_people(db);
    add_trial(db, 9, 1, "static", 0);
    exec(db, "UPDATE trial_kinematics SET L4_m = 0.02, valid = X'0001010101010101010101010101010101010101'");
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.frames_null, NA);
    char *why = q_text(db, "SELECT null_reason FROM trial_dynamics WHERE trial_id = 9");
    assert_non_null(why);
    assert_non_null(strstr(why, "1 frames without kinematics"));
    assert_non_null(strstr(why, "19 frames the engines refused"));
    free(why);
    assert_int_equal(q_int(db, "SELECT frames_null FROM trial_dynamics WHERE trial_id = 9"), NA);
    size_t n;
    double *net = q_blob(db, "net", 9, "lagrange", &n);
    assert_non_null(net);
    for (size_t i = 0; i < n; i++)
        assert_true(isnan(net[i]));
    free(net);
    db_close(db);
}

/* The arm's lab is the throw's heading frame: the same pitch recorded in a session throwing
 * along +Y (the trunk origin turned 90 deg about the vertical, angles unchanged since
 * they are measured against the heading) gives the same moments and heading-frame forces. */
static void test_heading(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("heading.db");
    add_people(db);
    exec(db, "INSERT INTO session (id, pitcher_id, date, throw_direction) VALUES (5, 1, '2026-03-01', '+Y')");
    add_trial(db, 2, 1, "pitch", 0);
    add_trial_only(db, 10, 5, "pitch", 0, XF_ROT90);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 2);
    size_t n;
    double *a = q_blob(db, "net", 2, "lagrange", &n), *b = q_blob(db, "net", 10, "lagrange", &n);
    assert_true(a && b);
    for (size_t i = 0; i < NB; i++) {
        if (i == NULL_FRAME)
            continue;
        double big = 0;
        for (size_t c = 0; c < NQ; c++)
            big = fmax(big, fabs(a[i * NQ + c]));
        for (size_t c = 0; c < NQ; c++)
            ASSERT_NEAR(b[i * NQ + c], a[i * NQ + c], 1e-9 * big);
    }
    free(a);
    free(b);
    db_close(db);
}

/* The kinematics' own GHJC (trial_kinematics.ghjc_trunk_* and the lab path ghjc): the stored
 * mean is the arm's base; with ghjc_path = 1 the base follows the path.  A GHJC rising at constant acceleration a under a still arm is
 * gravity g + a (the moment is m (g + a) d summed), and Lagrange = Newton-Euler holds on a
 * moving base. */
static void test_kinematics_ghjc(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("ghjc.db");
    add_people(db);
    add_trial(db, 1, 1, "static", 0);
    add_trial(db, 2, 1, "pitch", 0);
    const double shift[3] = {0.0031, -0.0027, 0.0019};
    char sql[400];
    snprintf(sql, sizeof sql, "UPDATE trial_kinematics SET ghjc_trunk_x_m = %.17g, ghjc_trunk_y_m = %.17g, "
             "ghjc_trunk_z_m = %.17g WHERE trial_id = 1", GH[0] + shift[0], GH[1] + shift[1], GH[2] + shift[2]);
    exec(db, sql);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    static const char *const gc[3] = {"ghjc_x_m", "ghjc_y_m", "ghjc_z_m"};
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(q_dbl(db, "SELECT %s FROM trial_dynamics WHERE trial_id = 1", gc[k]), GH[k] + shift[k], 1e-15);
    char *src = q_text(db, "SELECT ghjc_source FROM trial_dynamics WHERE trial_id = 1");
    assert_string_equal(src, "kinematics");
    free(src);
    src = q_text(db, "SELECT ghjc_source FROM trial_dynamics WHERE trial_id = 2");
    assert_string_equal(src, "kinematics");
    free(src);

    /* The paths: the static arm's GHJC rises at a = 3.7 m/s^2; the pitch's wobbles. */
    const double acc = 3.7;
    double path[NB * 3];
    for (size_t i = 0; i < NA; i++) {
        double t = (double)i / RATE;
        for (int k = 0; k < 3; k++)
            path[3 * i + (size_t)k] = O[k] + GH[k] + (k == 2 ? 0.5 * acc * t * t : 0.0);
    }
    sqlite3_stmt *up = prep(db, "UPDATE trial_kinematics SET ghjc = ?1 WHERE trial_id = ?2");
    bind_doubles(up, 1, path, NA * 3);
    sqlite3_bind_int(up, 2, 1);
    assert_int_equal(sqlite3_step(up), SQLITE_DONE);
    sqlite3_reset(up);
    for (size_t i = 0; i < NB; i++) {
        double t = (double)i / RATE;
        for (int k = 0; k < 3; k++)
            path[3 * i + (size_t)k] = O[k] + GH[k] + 0.013 * sin(17.0 * t + k);
    }
    bind_doubles(up, 1, path, NB * 3);
    sqlite3_bind_int(up, 2, 2);
    assert_int_equal(sqlite3_step(up), SQLITE_DONE);
    sqlite3_finalize(up);
    exec(db, "UPDATE model_param SET value = 1 WHERE name = 'ghjc_path'");
    exec(db, "UPDATE model_param SET value = 0 WHERE name = 'ball_mass_newton'");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 4);
    assert_int_equal(st.check_flagged, 0);
    assert_true(st.check_max_rel_diff <= 1e-9);
    src = q_text(db, "SELECT group_concat(ghjc_source) FROM trial_dynamics");
    assert_string_equal(src, "path,path,path,path");
    free(src);
    size_t n;
    double *net = q_blob(db, "net", 1, "newton", &n);
    assert_non_null(net);
    const double abd = static_abd(MASS1) * (G + acc) / G;
    for (size_t i = 0; i < NA; i++)
        ASSERT_NEAR(net[i * NQ + 6], abd, grid_tol(net, n, NQ, 6));
    free(net);
    ASSERT_NEAR(q_dbl(db, "SELECT ghjc_x_m FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'"), GH[0], 1e-15);
    /* Under deriv_method spline the path's rates come from the smoothing spline: a smooth
     * path's moment stays near the exact one; a bad cutoff, no rate or no finite sample of the
     * path fail the trial. */
    exec(db, "UPDATE trial_kinematics SET deriv_method = 'spline', input_hash = 'spline' WHERE trial_id = 1");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    net = q_blob(db, "net", 1, "lagrange", &n);
    assert_non_null(net);
    ASSERT_NEAR(net[(NA / 2) * NQ + 6], abd, 0.05 * abd);
    free(net);
    struct { const char *sql, *undo, *needle; } bad[] = {
        {"UPDATE model_param SET value = -3 WHERE name = 'deriv_spline_cutoff_hz'",
         "UPDATE model_param SET value = 15 WHERE name = 'deriv_spline_cutoff_hz'", "derivatives of the GHJC path"},
        {"UPDATE trial_kinematics SET rate_hz = NULL WHERE trial_id = 1",
         "UPDATE trial_kinematics SET rate_hz = 250 WHERE trial_id = 1", "point rate"},
        {"UPDATE trial_kinematics SET deriv_method = 'central' WHERE trial_id = 1", "SELECT 1",
         "no frame has a GHJC path"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        exec(db, bad[k].sql);
        if (k == 2) { /* a path with no finite sample */
            for (size_t i = 0; i < NA * 3; i++)
                path[i] = NAN;
            up = prep(db, "UPDATE trial_kinematics SET ghjc = ?1 WHERE trial_id = 1");
            bind_doubles(up, 1, path, NA * 3);
            assert_int_equal(sqlite3_step(up), SQLITE_DONE);
            sqlite3_finalize(up);
        }
        compute_dyn_options fo = {.models = COMPUTE_DYN_LAGRANGE, .trial_id = 1, .force = 1};
        pl_err ferr;
        int frc = compute_dyn_run(db, &fo, &st, &ferr);
        if (frc != PL_EPARTIAL)
            print_error("case %zu: %d %s\n", k, frc, ferr.msg);
        assert_int_equal(frc, PL_EPARTIAL);
        char *reason = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'");
        assert_non_null(reason);
        if (!strstr(reason, bad[k].needle)) {
            print_error("reason \"%s\" lacks \"%s\"\n", reason, bad[k].needle);
            fail();
        }
        free(reason);
        exec(db, bad[k].undo);
    }
    /* A trial without a stored path cannot follow it. */
    exec(db, "UPDATE trial_kinematics SET ghjc = NULL, input_hash = 'changed' WHERE trial_id = 2");
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_EPARTIAL);
    char *why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 2 AND model = 'lagrange'");
    assert_non_null(why);
    assert_non_null(strstr(why, "no GHJC path"));
    free(why);
    db_close(db);
}

/* Measured widths win for the radii; a pitch whose events were not found gets no ball and no
 * cycle; trials whose kinematics hold no landmarks or GHJC fail with their reason;
 * a check tolerance nothing can meet flags every pair. */
static void test_more_inputs(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("more.db");
    add_people(db);
    exec(db, "UPDATE anthropometrics SET elbow_width_m = 0.0918, wrist_width_m = 0.0611 WHERE pitcher_id = 1");
    add_trial(db, 1, 1, "static", 0);
    add_trial(db, 2, 1, "pitch", 0);
    exec(db, "UPDATE trial_kinematics SET events_status = 'missing' WHERE trial_id = 2; DELETE FROM trial_event;");
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.no_cycle, 4);
    ASSERT_NEAR(q_dbl(db, "SELECT L3_m FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'"), 0.0459, 1e-15);
    ASSERT_NEAR(q_dbl(db, "SELECT L6_m FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'"), 0.03055, 1e-15);
    ASSERT_NEAR(q_dbl(db, "SELECT L8_m FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'"), 0.03055, 1e-15);
    char *src = q_text(db, "SELECT radii_source FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'");
    assert_string_equal(src, "L3 measured elbow width, L6 = L8 measured wrist width");
    free(src);
    src = q_text(db, "SELECT ball_note FROM trial_dynamics WHERE trial_id = 2 AND model = 'newton'");
    assert_string_equal(src, "no ball release found: the ball is left out");
    free(src);
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_moment"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM moment_summary"), 0);

    exec(db, "UPDATE model_param SET value = 1e-300 WHERE name = 'dyn_check_tolerance'");
    char *out = NULL;
    size_t outn = 0;
    FILE *msg = open_memstream(&out, &outn);
    assert_non_null(msg);
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, msg), PL_OK);
    fclose(msg);
    assert_int_equal(st.check_flagged, 2); /* the two engines round differently on both trials */
    assert_non_null(strstr(out, "Lagrange and Newton-Euler differ"));
    free(out);
    exec(db, "UPDATE model_param SET value = 1e-9 WHERE name = 'dyn_check_tolerance'");

    struct { const char *sql, *needle; } bad[] = {
        {"UPDATE trial_kinematics SET rsaa_trunk_y_m = NULL, landmark_note = 'no frame had them' WHERE trial_id = 3",
         "no frame had them"},
        {"UPDATE trial_kinematics SET ghjc_trunk_z_m = NULL, landmark_note = NULL WHERE trial_id = 3", "recompute"},
        {"UPDATE trial_kinematics SET frames = 0 WHERE trial_id = 3", "outside 1..10,000,000"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        exec(db, "DELETE FROM trial WHERE id = 3");
        add_trial(db, 3, 1, "static", 0);
        exec(db, bad[k].sql);
        compute_dyn_options o = {.models = COMPUTE_DYN_LAGRANGE, .trial_id = 3};
        pl_err err;
        assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EPARTIAL);
        char *why = q_text(db, "SELECT reason FROM trial_dynamics WHERE trial_id = 3");
        assert_non_null(why);
        if (!strstr(why, bad[k].needle)) {
            print_error("reason \"%s\" lacks \"%s\"\n", why, bad[k].needle);
            fail();
        }
        free(why);
        assert_int_equal(q_int(db, "SELECT count(*) FROM trial_dynamics WHERE trial_id = 3 AND net IS NULL"), 1);
    }
    exec(db, "DELETE FROM model_param WHERE name = 'segment_table'");
    compute_dyn_options o = {.models = COMPUTE_DYN_LAGRANGE};
    pl_err err;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "segment_table"));
    db_close(db);
}

/* A frame without kinematics inside the pitch cycle gives NULL at its cycle point, while the
 * whole frames beside it keep their values. */
static void test_cycle_gap(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("gap.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    unsigned char valid[NB];
    memset(valid, 1, sizeof valid);
    valid[NULL_FRAME] = 0;
    valid[FC + 40] = 0;
    sqlite3_stmt *up = prep(db, "UPDATE trial_kinematics SET valid = ?1 WHERE trial_id = 2");
    sqlite3_bind_blob(up, 1, valid, NB, SQLITE_STATIC);
    assert_int_equal(sqlite3_step(up), SQLITE_DONE);
    sqlite3_finalize(up);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE, &st, NULL), PL_OK);
    assert_int_equal(st.frames_null, 2);
    size_t n;
    double *net = q_blob(db, "net", 2, "lagrange", &n);
    assert_non_null(net);
    assert_true(isnan(q_dbl(db, "SELECT elbow_flexion_net_nm FROM cycle_moment WHERE point = 40")));
    assert_true(isnan(q_dbl(db, "SELECT gh_rotation_drive_nm FROM cycle_moment WHERE point = 40")));
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_moment WHERE gh_rotation_net_nm IS NULL"), 1);
    for (int j = 39; j <= 41; j += 2) {
        double v = q_dbl(db, "SELECT elbow_flexion_net_nm FROM cycle_moment WHERE point = %d", j);
        ASSERT_NEAR(v, net[(size_t)(FC + j) * NQ + 9], 2 * grid_tol(net, n, NQ, 9));
    }
    free(net);
    db_close(db);
}

/* ---- end to end: C3D file -> import -> kinematics -> dynamics ------------------------------ */

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* The static arm written as a C3D file: the 12 body markers placed so that the kinematics
 * stage's offset-fallback GHJC (RSAC - 0.17 |RSAC - EJC| Z_T, MODEL.md 2) lands on GH, the arm
 * abducted 90 deg with the elbow and wrist straight; then every stage in turn. */
static void test_end_to_end_static(void **state)
{
    (void)state;
    char dir[320], path[400], buf[1200];
    snprintf(dir, sizeof dir, "%s/e2e", tmpdir);
    assert_int_equal(mkdir(dir, 0777), 0);
    const double L4 = 0.2984, L5 = 0.2577, L7 = 0.1862, e = 0.0431, w = 0.0296;
    const double d = 0.17 * L4 / sqrt(1 - 0.17 * 0.17);
    enum { C7, T10, CLAV, STRN, RSAA, RSAC, RSPC, RELB, REMP, RWRA, RWRB, RFIN, NMK };
    static const char *const labels[NMK] = {"C7",   "T10",  "CLAV", "STRN", "RSAA", "RSAC",
                                            "RSPC", "RELB", "REMP", "RWRA", "RWRB", "RFIN"};
    double rel[NMK][3] = {{-0.1, 0, 0.25}, {-0.1, 0, -0.2}, {0.1, 0, 0.2}, {0.08, 0, -0.2}};
    const double ejc[3] = {GH[0], GH[1] - L4, GH[2]}, wjc[3] = {GH[0], GH[1] - L4 - L5, GH[2]};
    const double rsac[3] = {GH[0], GH[1], GH[2] + d};
    for (int k = 0; k < 3; k++) {
        rel[RSAC][k] = rsac[k];
        rel[RSAA][k] = rsac[k] + (k == 0 ? 0.031 : k == 1 ? 0.012 : -0.006);
        rel[RSPC][k] = rsac[k] + (k == 0 ? -0.042 : k == 1 ? 0.017 : -0.011);
        rel[RELB][k] = ejc[k] + (k == 2 ? e : 0);
        rel[REMP][k] = ejc[k] - (k == 2 ? e : 0);
        rel[RWRA][k] = wjc[k] + (k == 2 ? w : 0);
        rel[RWRB][k] = wjc[k] - (k == 2 ? w : 0);
        rel[RFIN][k] = wjc[k] - (k == 1 ? L7 / 2 : 0);
    }
    const size_t nf = 60;
    float *pts = malloc(nf * NMK * 4 * sizeof *pts);
    assert_non_null(pts);
    for (size_t i = 0; i < nf; i++)
        for (int m = 0; m < NMK; m++) {
            for (int k = 0; k < 3; k++)
                pts[(i * NMK + (size_t)m) * 4 + (size_t)k] = (float)(1000.0 * (O[k] + rel[m][k]));
            pts[(i * NMK + (size_t)m) * 4 + 3] = 0.5f;
        }
    c3dw_trial t = {.point_rate = RATE, .n_frames = nf, .n_points = NMK, .point_labels = labels,
                    .point_units = "mm", .points = pts};
    c3dw_error ce;
    snprintf(path, sizeof path, "%s/static_arm.c3d", dir);
    assert_int_equal(c3dw_write_file(&t, path, 0, &ce), 0);
    free(pts);
    snprintf(buf, sizeof buf, "%s/subjects.csv", dir);
    write_text(buf, "pitcher,throws,height_m,mass_kg\nPS,R,1.87,86.4\n");
    snprintf(buf, sizeof buf, "%s/trials.csv", dir);
    char rows[700];
    snprintf(rows, sizeof rows, "file,pitcher,session_date,kind\n%s,PS,2026-04-02,static\n", path);
    write_text(buf, rows);

    sqlite3 *db = fresh_db("e2e.db");
    pl_err err;
    char *paths[] = {dir};
    FILE *quiet = fopen("/dev/null", "w");
    assert_non_null(quiet);
    ingest_options io = {.msg = quiet, .jobs = 1};
    ingest_stats is;
    assert_int_equal(ingest_c3d(db, paths, 1, &io, &is, &err), PL_OK);
    size_t nrows;
    snprintf(buf, sizeof buf, "%s/subjects.csv", dir);
    assert_int_equal(ingest_subjects_csv(db, buf, &nrows, &err), PL_OK);
    snprintf(buf, sizeof buf, "%s/trials.csv", dir);
    assert_int_equal(ingest_trials_csv(db, buf, &nrows, &err), PL_OK);
    compute_kin_options ko = {.jobs = 1, .msg = quiet};
    compute_kin_stats ks;
    int krc = compute_kin(db, &ko, &ks, &err);
    if (krc)
        print_error("kinematics: %s\n", err.msg);
    assert_int_equal(krc, PL_OK);
    assert_int_equal(ks.computed, 1);
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .msg = quiet};
    compute_dyn_stats ds;
    int drc = compute_dyn_run(db, &dopt, &ds, &err);
    if (drc)
        print_error("dynamics: %s\n", err.msg);
    assert_int_equal(drc, PL_OK);
    assert_int_equal(ds.computed, 2);
    fclose(quiet);

    /* The kinematics' estimates of the geometry written, then the closed form with them. */
    const double M = 86.4, mu = 0.0263 * M, mf = 0.0161 * M, mh = 0.0065 * M;
    ASSERT_NEAR(q_dbl(db, "SELECT L4_m FROM trial_dynamics WHERE model = 'lagrange'"), L4, 1e-6);
    ASSERT_NEAR(q_dbl(db, "SELECT L5_m FROM trial_dynamics WHERE model = 'lagrange'"), L5, 1e-6);
    ASSERT_NEAR(q_dbl(db, "SELECT L7_m FROM trial_dynamics WHERE model = 'lagrange'"), L7, 1e-6);
    static const char *const gc[3] = {"ghjc_x_m", "ghjc_y_m", "ghjc_z_m"};
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(q_dbl(db, "SELECT %s FROM trial_dynamics WHERE model = 'newton'", gc[k]), GH[k], 1e-6);
    const double abd = G * (mu * L4 / 2 + mf * (L4 + L5 / 2) + mh * (L4 + L5 + L7 / 2));
    long long id = q_int(db, "SELECT id FROM trial");
    char *src = q_text(db, "SELECT group_concat(ghjc_source) FROM trial_dynamics");
    assert_string_equal(src, "kinematics,kinematics");
    free(src);
    /* The landmarks the kinematics stored: the markers written, in T (O and identity axes). */
    static const char *const lc[9] = {"rsac_trunk_x_m", "rsac_trunk_y_m", "rsac_trunk_z_m",
                                      "clav_trunk_x_m", "clav_trunk_y_m", "clav_trunk_z_m",
                                      "rsaa_trunk_x_m", "rsaa_trunk_y_m", "rsaa_trunk_z_m"};
    const int lm_marker[3] = {RSAC, CLAV, RSAA};
    for (int k = 0; k < 9; k++)
        ASSERT_NEAR(q_dbl(db, "SELECT %s FROM trial_kinematics", lc[k]), rel[lm_marker[k / 3]][k % 3], 1e-6);
    static const char *const models[2] = {"lagrange", "newton"};
    for (int m = 0; m < 2; m++) {
        size_t n;
        double *net = q_blob(db, "net", id, models[m], &n);
        assert_non_null(net);
        assert_int_equal(n, nf * NQ);
        for (size_t i = 0; i < nf; i++) {
            ASSERT_NEAR(net[i * NQ + 6], abd, 1e-5 * abd);
            ASSERT_NEAR(net[i * NQ + 9], 0.0, 1e-5 * abd);
        }
        free(net);
    }
    db_close(db);
}

/* The pitch's q(t) for loads_reference.h: pitch_state at a continuous frame position. */
static void pitch_q(double t, double q[NQ], const void *ctx)
{
    (void)ctx;
    static const double a[NQ] = {0.41, 0.23, 1.07, 0.18, 0.09, -0.62, 1.43, 0.21, -0.55, 1.12, 0.13, 0.05, 0.37};
    static const double b[NQ] = {0.63, 0.11, 0.05, 0.32, 0.17, 1.24, 0.27, 0.43, 1.61, 0.71, 0.44, 0.19, 0.58};
    static const double w[NQ] = {7.3, 5.1, 9.7, 11.2, 8.4, 14.9, 12.6, 10.3, 24.7, 19.8, 21.3, 16.1, 18.5};
    static const double ph[NQ] = {0.3, 1.1, -0.7, 0.2, 2.1, -1.3, 0.8, -0.4, 1.7, -2.2, 0.5, 1.9, -0.9};
    for (int c = 0; c < NQ; c++)
        q[c] = a[c] + b[c] * sin(w[c] * t + ph[c]);
}

/* Integral of the piecewise-linear interpolant of p[from..to] (+ p2, stride apart): positive
 * and negative parts, the second implementation the stored energies are checked against. */
static void pl_integral(const double *p, const double *p2, size_t stride, size_t from, size_t to, double h,
                        double *pos, double *neg)
{
    *pos = *neg = 0;
    for (size_t i = from; i < to; i++) {
        const double a = p[i * stride] + (p2 ? p2[i * stride] : 0), b = p[(i + 1) * stride] + (p2 ? p2[(i + 1) * stride] : 0);
        if (a * b >= 0) {
            const double area = 0.5 * h * (a + b);
            if (area > 0)
                *pos += area;
            else
                *neg -= area;
        } else {
            const double z = h * fabs(a) / (fabs(a) + fabs(b)); /* where the line crosses 0 */
            const double first = 0.5 * z * a, second = 0.5 * (h - z) * b;
            *pos += fmax(first, 0) + fmax(second, 0);
            *neg -= fmin(first, 0) + fmin(second, 0);
        }
    }
}

/* The stored loads of a moving pitch (both models; the Newtonian one with the ball until BR)
 * against the independent Newton-Euler sums of loads_reference.h on the stored bodies; the
 * cycle, event, peak and energy rows and the export columns against the stored BLOBs. */
static void test_loads(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("loads.db");
    add_people(db);
    add_trial(db, 2, 1, "pitch", 0);
    compute_dyn_stats st;
    assert_int_equal(run(db, COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, &st, NULL), PL_OK);
    assert_int_equal(st.computed, 2);
    static const char *const models[2] = {"lagrange", "newton"};
    for (int m = 0; m < 2; m++) {
        const char *w = models[m];
        ref_arm ra = {.g = G};
        ra.m[1] = q_dbl(db, "SELECT mass_upper_arm_kg FROM trial_dynamics WHERE trial_id = 2 AND model = '%s'", w);
        ra.m[2] = q_dbl(db, "SELECT mass_forearm_kg FROM trial_dynamics WHERE trial_id = 2 AND model = '%s'", w);
        ra.m[3] = q_dbl(db, "SELECT mass_hand_kg FROM trial_dynamics WHERE trial_id = 2 AND model = '%s'", w);
        ra.L4 = Ls[3];
        ra.L5 = Ls[4];
        ra.L7 = Ls[6];
        ra.r3 = Ls[2];
        ra.r6 = Ls[5];
        ra.r8 = Ls[7];
        static const char *const gc[3] = {"ghjc_x_m", "ghjc_y_m", "ghjc_z_m"};
        for (int k = 0; k < 3; k++)
            ra.ghjc[k] = q_dbl(db, "SELECT %s FROM trial_dynamics WHERE trial_id = 2 AND model = '%s'", gc[k], w);
        const double ball = q_dbl(db, "SELECT ball_mass_kg FROM trial_dynamics WHERE trial_id = 2 AND model = '%s'", w);
        ASSERT_NEAR(ball, m == 1 ? 0.145 : 0.0, 1e-15);
        size_t nl, np;
        double *L = q_blob(db, "loads", 2, w, &nl), *P = q_blob(db, "power", 2, w, &np);
        assert_true(L && P);
        assert_int_equal(nl, NB * 36);
        assert_int_equal(np, NB * 9);
        for (size_t i = 0; i < NB; i++) {
            if (i == NULL_FRAME) {
                for (int k = 0; k < 36; k++)
                    assert_true(isnan(L[i * 36 + (size_t)k]));
                continue;
            }
            ra.ball = i < BR ? ball : 0.0;
            double rv[36], rp[9], sc[9];
            ref_loads(&ra, pitch_q, NULL, (double)i / RATE, 2e-4, rv, rp, sc);
            for (int j = 0; j < 3; j++) {
                double bigf = 0, bigm = 0;
                for (int k = 0; k < 12; k++) {
                    if (k % 6 < 3)
                        bigf = fmax(bigf, fabs(rv[12 * j + k]));
                    else
                        bigm = fmax(bigm, fabs(rv[12 * j + k]));
                }
                for (int k = 0; k < 12; k++)
                    ASSERT_NEAR(L[i * 36 + (size_t)(12 * j + k)], rv[12 * j + k],
                                1e-6 * (k % 6 < 3 ? bigf : bigm) + grid_tol(L, nl, 36, (size_t)(12 * j + k)));
                for (int k = 0; k < 3; k++)
                    ASSERT_NEAR(P[i * 9 + (size_t)(3 * k + j)], rp[3 * k + j],
                                1e-6 * sc[3 * k + j] + grid_tol(P, np, 9, (size_t)(3 * k + j)));
            }
        }
        /* cycle point j is frame FC + j; event rows at their frames */
        for (int j = 0; j <= 100; j += 11) {
            ASSERT_NEAR(q_dbl(db, "SELECT elbow_moment_x_nm FROM cycle_load WHERE trial_id = 2 AND model = '%s' AND "
                                  "point = %d", w, j), L[(size_t)(FC + j) * 36 + 15], 2 * grid_tol(L, nl, 36, 15));
            ASSERT_NEAR(q_dbl(db, "SELECT shoulder_prox_moment_z_nm FROM cycle_load WHERE trial_id = 2 AND model = '%s' "
                                  "AND point = %d", w, j), L[(size_t)(FC + j) * 36 + 11], 2 * grid_tol(L, nl, 36, 11));
        }
        ASSERT_NEAR(q_dbl(db, "SELECT wrist_force_y_n FROM event_load WHERE trial_id = 2 AND model = '%s' AND event = 'BR'",
                          w), L[BR * 36 + 25], grid_tol(L, nl, 36, 25));
        assert_int_equal(q_int(db, "SELECT count(*) FROM load_peak WHERE trial_id = 2 AND model = '%s'", w), 36);
        /* peaks of the shoulder compressive force over FC..MIR, with frame and percent */
        double mx = -INFINITY, mn = INFINITY;
        int ax = -1, an = -1;
        for (int i = FC; i <= MIR; i++) {
            const double v = L[(size_t)i * 36 + 2];
            if (v > mx) {
                mx = v;
                ax = i;
            }
            if (v < mn) {
                mn = v;
                an = i;
            }
        }
        const char *pk = "FROM load_peak WHERE trial_id = 2 AND model = '%s' AND component = 'shoulder_force_z_n'";
        char sql[256];
        snprintf(sql, sizeof sql, "SELECT max_value %s", pk);
        ASSERT_NEAR(q_dbl(db, sql, w), mx, grid_tol(L, nl, 36, 2));
        snprintf(sql, sizeof sql, "SELECT max_frame %s", pk);
        assert_int_equal(q_int(db, sql, w), ax);
        snprintf(sql, sizeof sql, "SELECT max_pct %s", pk);
        ASSERT_NEAR(q_dbl(db, sql, w), (double)(ax - FC), 1e-12);
        snprintf(sql, sizeof sql, "SELECT min_value %s", pk);
        ASSERT_NEAR(q_dbl(db, sql, w), mn, grid_tol(L, nl, 36, 2));
        snprintf(sql, sizeof sql, "SELECT min_frame %s", pk);
        assert_int_equal(q_int(db, sql, w), an);
        /* energies FC..BR (no FP100 event here) by the second implementation */
        double pos, neg;
        assert_int_equal(q_int(db, "SELECT start_frame FROM trial_load WHERE trial_id = 2 AND model = '%s'", w), FC);
        char *se = q_text(db, "SELECT start_event FROM trial_load WHERE trial_id = 2 AND model = '%s'", w);
        assert_non_null(se);
        assert_string_equal(se, "FC");
        free(se);
        static const char *const jn[2] = {"shoulder", "elbow"};
        for (int j = 0; j < 2; j++) {
            double opos, oneg; /* what the proximal segment gave up across the joint */
            pl_integral(P + j, P + 6 + j, 9, FC, BR, 1.0 / RATE, &opos, &oneg);
            assert_true(opos > 0 && oneg > 0);
            pl_integral(P + 3 + j, NULL, 9, FC, BR, 1.0 / RATE, &pos, &neg);
            const double tr = q_dbl(db, "SELECT %s_transfer_j FROM trial_load WHERE trial_id = 2 AND model = '%s'", jn[j], w);
            /* P is the stored power (on its grid), the energies integrate the in-memory
             * doubles: each integral over FC..BR differs by at most the grid over as many
             * frames. */
            const double gi = 3 * grid_all(P, np) * (BR - FC + 1) / RATE;
            ASSERT_NEAR(tr, opos - oneg - neg, 1.2e-7 * (opos + oneg + neg) + gi);
            ASSERT_NEAR(q_dbl(db, "SELECT %s_generation_j FROM trial_load WHERE trial_id = 2 AND model = '%s'", jn[j], w),
                        pos, 1.2e-7 * (pos + neg) + gi);
            ASSERT_NEAR(q_dbl(db, "SELECT %s_absorption_j FROM trial_load WHERE trial_id = 2 AND model = '%s'", jn[j], w),
                        neg, 1.2e-7 * (pos + neg) + gi);
            assert_true(pos > 0 && neg > 0);
        }
        /* export: the 36 columns and the field's names */
        compute_dyn_columns *ec = NULL;
        pl_err err;
        assert_int_equal(compute_dyn_export_columns(db, 2, w, &ec, &err), PL_OK);
        const size_t c0 = 10 * 7 + 3 + 15;
        assert_string_equal(ec->names[c0], "shoulder_force_x_n");
        assert_string_equal(ec->names[c0 + 5], "shoulder_moment_z_nm");
        assert_string_equal(ec->names[c0 + 6], "shoulder_prox_force_x_n");
        assert_string_equal(ec->names[c0 + 12 + 3], "elbow_moment_x_nm");
        assert_string_equal(ec->names[c0 + 35], "wrist_prox_moment_z_nm");
        static const char *const fnames[5] = {"elbow_varus_moment_nm", "elbow_compressive_force_n",
                                              "shoulder_compressive_force_n", "shoulder_anterior_force_n",
                                              "shoulder_internal_rotation_moment_nm"};
        static const size_t fcomp[5] = {15, 14, 2, 0, 5};
        for (int k = 0; k < 5; k++)
            assert_string_equal(ec->names[c0 + 36 + (size_t)k], fnames[k]);
        for (size_t i = 0; i < NB; i += 9) {
            const double *row = &ec->values[i * ec->ncol];
            for (int k = 0; k < 36; k++) {
                if (i == NULL_FRAME)
                    assert_true(isnan(row[c0 + (size_t)k]));
                else
                    ASSERT_NEAR(row[c0 + (size_t)k], L[i * 36 + (size_t)k], 0);
            }
            for (int k = 0; k < 5; k++)
                if (i != NULL_FRAME)
                    ASSERT_NEAR(row[c0 + 36 + (size_t)k], L[i * 36 + fcomp[k]], 0);
        }
        compute_dyn_columns_free(ec);
        free(L);
        free(P);
    }
    /* The poi view: OBP's names over the stored angles, loads and energies of the 'newton' model. */
    exec(db, "UPDATE trial_event SET gh_abduction = 1.6312, gh_horizontal_abduction = 0.2171, gh_rotation = -2.9473, "
             "elbow_flexion = 1.5012, wrist_pronation = 0.4133, trunk_tilt = 0.3021, trunk_lean = 0.1447, "
             "trunk_rotation = -1.2019 WHERE trial_id = 2 AND event = 'MER';"
             "UPDATE trial_event SET trunk_rotation = -1.4806, gh_rotation = -1.0422 WHERE trial_id = 2 AND event = 'FC';"
             "UPDATE trial_kinematics SET peak_ir_velocity_rps = 79.31 WHERE trial_id = 2");
    const double deg = 180.0 / M_PI;
    const char *pw = "FROM poi WHERE trial_id = 2";
    assert_int_equal(q_int(db, "SELECT count(*) FROM poi"), 1);
    char *fe = q_text(db, "SELECT fp_event %s", pw);
    assert_non_null(fe);
    assert_string_equal(fe, "FC");
    free(fe);
    ASSERT_NEAR(q_dbl(db, "SELECT max_shoulder_external_rotation %s", pw), 2.9473 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT shoulder_external_rotation_mer %s", pw), 2.9473 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT shoulder_external_rotation_fp %s", pw), 1.0422 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT torso_rotation_fp %s", pw), -1.4806 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT torso_rotation_mer %s", pw), -1.2019 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT torso_lateral_tilt_mer %s", pw), 0.1447 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT elbow_pronation_mer %s", pw), 0.4133 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT shoulder_horizontal_abduction_mer %s", pw), 0.2171 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT max_shoulder_internal_rotational_velo %s", pw), 79.31 * deg, 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT elbow_varus_moment %s", pw),
                q_dbl(db, "SELECT max_value FROM load_peak WHERE trial_id = 2 AND model = 'newton' AND "
                          "component = 'elbow_moment_x_nm'"), 0);
    ASSERT_NEAR(q_dbl(db, "SELECT shoulder_internal_rotation_moment %s", pw),
                q_dbl(db, "SELECT max_value FROM load_peak WHERE trial_id = 2 AND model = 'newton' AND "
                          "component = 'shoulder_moment_z_nm'"), 0);
    ASSERT_NEAR(q_dbl(db, "SELECT elbow_absorption_fp_br %s", pw),
                q_dbl(db, "SELECT elbow_absorption_j FROM trial_load WHERE trial_id = 2 AND model = 'newton'"), 0);
    /* normalised peaks: the pitcher is 1.88 m and MASS1 kg */
    const double varus = q_dbl(db, "SELECT peak_elbow_varus_moment_nm FROM load_summary WHERE trial_id = 2 AND "
                                   "model = 'newton'");
    ASSERT_NEAR(q_dbl(db, "SELECT peak_elbow_varus_moment_pct_bw_ht FROM moment_summary WHERE trial_id = 2 AND "
                          "model = 'newton'"), 100 * varus / (MASS1 * G * 1.88), 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT peak_elbow_varus_moment_nm_per_kg FROM trial_summary WHERE trial_id = 2"),
                varus / MASS1, 1e-12);
    const double comp = q_dbl(db, "SELECT peak_shoulder_compressive_force_n FROM trial_summary WHERE trial_id = 2");
    ASSERT_NEAR(q_dbl(db, "SELECT peak_shoulder_compressive_force_pct_bw FROM trial_summary WHERE trial_id = 2"),
                100 * comp / (MASS1 * G), 1e-9);

    const double ebr = q_dbl(db, "SELECT elbow_moment_x_nm FROM event_load WHERE trial_id = 2 AND model = 'newton' "
                                 "AND event = 'BR'");
    ASSERT_NEAR(q_dbl(db, "SELECT elbow_moment_x_pct_bw_ht FROM event_load_normalised WHERE trial_id = 2 AND "
                          "model = 'newton' AND event = 'BR'"), 100 * ebr / (MASS1 * G * 1.88), 1e-9);
    const double sc40 = q_dbl(db, "SELECT shoulder_prox_force_z_n FROM cycle_load WHERE trial_id = 2 AND "
                                  "model = 'lagrange' AND point = 40");
    ASSERT_NEAR(q_dbl(db, "SELECT shoulder_prox_force_z_pct_bw FROM cycle_load_normalised WHERE trial_id = 2 AND "
                          "model = 'lagrange' AND point = 40"), 100 * sc40 / (MASS1 * G), 1e-9);
    ASSERT_NEAR(q_dbl(db, "SELECT wrist_moment_y_nm_per_kg FROM cycle_load_normalised WHERE trial_id = 2 AND "
                          "model = 'lagrange' AND point = 40"),
                q_dbl(db, "SELECT wrist_moment_y_nm FROM cycle_load WHERE trial_id = 2 AND model = 'lagrange' AND "
                          "point = 40") / MASS1, 1e-12);

    /* A foot plant at 100 % body weight, when the kinematics found one, starts the integral. */
    exec(db, "INSERT INTO trial_event (trial_id, event, frame, time_s, pct, method) "
             "VALUES (2, 'FP100', 14, 0.056, 4, 'force_plate')");
    compute_dyn_options o = {.models = COMPUTE_DYN_NEWTON, .force = 1};
    pl_err err;
    assert_int_equal(compute_dyn_run(db, &o, &st, &err), PL_OK);
    assert_int_equal(q_int(db, "SELECT start_frame FROM trial_load WHERE trial_id = 2 AND model = 'newton'"), 14);
    char *fp = q_text(db, "SELECT start_event FROM trial_load WHERE trial_id = 2 AND model = 'newton'");
    assert_non_null(fp);
    assert_string_equal(fp, "FP100");
    free(fp);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_closed_form), cmocka_unit_test(test_pitch),
        cmocka_unit_test(test_mass_scaling_and_skip), cmocka_unit_test(test_no_mass),
        cmocka_unit_test(test_ball),               cmocka_unit_test(test_errors),
        cmocka_unit_test(test_mirror_and_no_markers), cmocka_unit_test(test_landmark_registration),
        cmocka_unit_test(test_refused_frames),     cmocka_unit_test(test_heading),
        cmocka_unit_test(test_end_to_end_static),  cmocka_unit_test(test_kinematics_ghjc),
        cmocka_unit_test(test_more_inputs),        cmocka_unit_test(test_cycle_gap),
        cmocka_unit_test(test_loads),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
