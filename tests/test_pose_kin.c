/* test_pose_kin.c - markerless trials end to end: segment poses (C3D ROTATION data) written
 * with the C3D writer, imported with ingest_c3d (stored in segment_pose), and turned into
 * kinematics by compute_kin through src/kin/segpose.c.
 *
 * The poses are composed here from analytic joint-angle functions with elementary rotations
 * written in this file (MODEL.md 3: R_T = Ry(tilt) Rx(-lean) Rz(rot), R_H = R_T Rx(-abd)
 * Ry(hz) Rz(ax), R_F = R_H Ry(-flex), R_W = R_F Ry(-wflex) Rx(dev) Rz(pron)), so the expected
 * angles do not come from the code under test.  Checked:
 *   - filter off: every stored angle equals its function within float32 rounding;
 *   - the vendor's forearm pose carrying a pronation of its own changes nothing (the forearm
 *     is rebuilt as MODEL.md 2's hinge frame);
 *   - the default 15 Hz filter: within 0.1 deg;
 *   - poses given in the x right / y anterior / z proximal convention with pose_axes set to
 *     it give the same angles; the same file read as MODEL.md axes does not;
 *   - a left-handed pitcher's mirrored poses (left-arm labels) give the right-hander's angles;
 *   - the segment lengths L4, L5 and the GHJC note; the stored poses;
 *   - both dynamics engines run on the markerless trial and agree (the stage's own
 *     Lagrange / Newton-Euler check), with finite net moments at every frame;
 *   - the public Theia3D example: the elbow flexion at frame 100 equals the angle between the
 *     upper arm and forearm computed here from the file's bytes. */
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

#include "base/blob.h"
#include "c3d_write.h"
#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "kin_testutil.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define RATE 200.0
#define NF 160
#define NSEG 6 /* torso, upper arm, forearm, hand, lead foot, lead toes */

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

static mat mul(mat a, mat b)
{
    mat c;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += a.m[3 * i + k] * b.m[3 * k + j];
            c.m[3 * i + j] = s;
        }
    return c;
}

/* The analytic angles (rad) at frame i: index 0..9 = trunk tilt, lean, rotation, GH
 * abduction, horizontal abduction, rotation, elbow flexion, wrist flexion, deviation,
 * pronation. */
static void angles(size_t i, double a[10])
{
    double t = (double)i / RATE;
    a[0] = (10 + 8 * sin(2 * PI * 0.9 * t)) * DEG;
    a[1] = (5 + 6 * sin(2 * PI * 0.7 * t + 0.4)) * DEG;
    a[2] = (-30 + 25 * sin(2 * PI * 0.6 * t + 1.1)) * DEG;
    a[3] = (80 + 15 * sin(2 * PI * 0.8 * t)) * DEG;
    a[4] = (10 + 20 * sin(2 * PI * 0.5 * t + 0.3)) * DEG;
    a[5] = (-60 + 50 * sin(2 * PI * 0.75 * t + 0.2)) * DEG;
    a[6] = (70 + 30 * sin(2 * PI * 0.85 * t + 0.5)) * DEG;
    a[7] = (15 * sin(2 * PI * 0.9 * t + 0.9)) * DEG;
    a[8] = (5 + 8 * sin(2 * PI * 0.65 * t)) * DEG;
    a[9] = (30 + 20 * sin(2 * PI * 0.55 * t + 0.7)) * DEG;
}

typedef struct pose {
    mat R;
    double o[3]; /* m */
} pose;

/* The six poses of frame i in MODEL.md axes, lab frame, right arm. */
static void poses_at(size_t i, pose p[NSEG])
{
    double a[10];
    angles(i, a);
    double t = (double)i / RATE;
    mat RT = mul(mul(rot(1, a[0]), rot(0, -a[1])), rot(2, a[2]));
    mat RH = mul(mul(mul(RT, rot(0, -a[3])), rot(1, a[4])), rot(2, a[5]));
    mat RF = mul(RH, rot(1, -a[6]));
    mat RW = mul(mul(mul(RF, rot(1, -a[7])), rot(0, a[8])), rot(2, a[9]));
    double OT[3] = {0.3 * t, 0.02 * sin(3 * t), 1.35 + 0.01 * t};
    const double g[3] = {0.01, -0.19, 0.04}; /* right shoulder in the trunk frame */
    double gh[3], ejc[3], wjc[3];
    for (int r = 0; r < 3; r++) {
        gh[r] = OT[r];
        for (int k = 0; k < 3; k++)
            gh[r] += RT.m[3 * r + k] * g[k];
    }
    for (int r = 0; r < 3; r++) {
        ejc[r] = gh[r] - 0.295 * RH.m[3 * r + 2];
        wjc[r] = ejc[r] - 0.262 * RF.m[3 * r + 2];
    }
    p[0].R = RT;
    memcpy(p[0].o, OT, sizeof OT);
    p[1].R = RH;
    memcpy(p[1].o, gh, sizeof gh);
    /* The vendor's forearm pose turns about its long axis with the pronation. */
    p[2].R = mul(RF, rot(2, 0.6 * a[9]));
    memcpy(p[2].o, ejc, sizeof ejc);
    p[3].R = RW;
    memcpy(p[3].o, wjc, sizeof wjc);
    /* The lead foot glides, then stands still from frame 60. */
    double s = i < 60 ? (double)(60 - i) * 0.01 : 0;
    mat I = rot(2, 0);
    p[4].R = I;
    p[4].o[0] = 1.0 - s;
    p[4].o[1] = 0.12;
    p[4].o[2] = 0.08;
    p[5].R = I;
    p[5].o[0] = 1.15 - s;
    p[5].o[1] = 0.12;
    p[5].o[2] = 0.02;
}

/* Writes a trial of poses.  xright: store the axes as x right / y anterior / z proximal;
 * left: mirror the whole motion (lab Y -> -Y) and use left-arm labels. */
static void write_trial(const char *path, int xright, int left)
{
    const char *labels_r[NSEG] = {"torso_4X4", "r_uarm_4X4", "r_larm_4X4", "r_hand_4X4", "l_foot_4X4", "l_toes_4X4"};
    const char *labels_l[NSEG] = {"torso_4X4", "l_uarm_4X4", "l_larm_4X4", "l_hand_4X4", "r_foot_4X4", "r_toes_4X4"};
    float *rv = calloc(NF * NSEG * 17, sizeof *rv);
    for (size_t i = 0; i < NF; i++) {
        pose p[NSEG];
        poses_at(i, p);
        for (int s = 0; s < NSEG; s++) {
            double x[3], y[3], z[3], o[3];
            for (int r = 0; r < 3; r++) {
                x[r] = p[s].R.m[3 * r];
                y[r] = p[s].R.m[3 * r + 1];
                z[r] = p[s].R.m[3 * r + 2];
                o[r] = p[s].o[r];
            }
            if (left) {
                /* R' = M R M: x and z mirrored, y mirrored and reversed; origins mirrored. */
                x[1] = -x[1];
                z[1] = -z[1];
                y[0] = -y[0];
                y[2] = -y[2];
                o[1] = -o[1];
            }
            double px[3], py[3];
            for (int r = 0; r < 3; r++) {
                px[r] = xright ? -y[r] : x[r]; /* x right = minus MODEL.md's y (left) */
                py[r] = xright ? x[r] : y[r];  /* y anterior = MODEL.md's x */
            }
            float *m = &rv[(i * NSEG + (size_t)s) * 17];
            for (int r = 0; r < 3; r++) {
                m[r] = (float)px[r];
                m[4 + r] = (float)py[r];
                m[8 + r] = (float)z[r];
                m[12 + r] = (float)(1000.0 * o[r]);
            }
            m[15] = 1;
            m[16] = 0;
        }
    }
    c3dw_trial t = {0};
    t.point_rate = RATE;
    t.n_frames = NF;
    t.point_units = "mm";
    t.n_rotations = NSEG;
    t.rotation_labels = left ? labels_l : labels_r;
    t.rotations = rv;
    c3dw_error e;
    if (c3dw_write_file(&t, path, 0, &e) != 0)
        fail_msg("writing %s: %s", path, e.message);
    free(rv);
}

/* ---- database helpers -------------------------------------------------------------------- */

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_pose_kin_XXXXXX");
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

static sqlite3 *fresh(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.db", tmpdir, name);
    unlink(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    return db;
}

static void import_file(sqlite3 *db, const char *path)
{
    char *paths[] = {(char *)path};
    ingest_options o = {.msg = quiet(), .jobs = 1};
    ingest_stats st;
    pl_err err;
    pl_clear(&err);
    if (ingest_c3d(db, paths, 1, &o, &st, &err) != PL_OK)
        fail_msg("import: %s", err.msg);
}

static void exec(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK)
        fail_msg("%s: %s", sql, msg);
}

static void compute_ok(sqlite3 *db)
{
    compute_kin_options o = {.force = 1, .jobs = 1, .msg = quiet()};
    compute_kin_stats st;
    pl_err err;
    pl_clear(&err);
    if (compute_kin(db, &o, &st, &err) != PL_OK)
        fail_msg("compute: %s", err.msg);
    assert_int_equal(st.computed, 1);
}

/* The stored q of trial 1 (n x 13), malloc'd. */
static double *stored_q(sqlite3 *db, char *status, size_t n_status)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT status, reason, q FROM trial_kinematics WHERE trial_id = 1", -1,
                                        &st, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    snprintf(status, n_status, "%s %s", (const char *)sqlite3_column_text(st, 0),
             sqlite3_column_text(st, 1) ? (const char *)sqlite3_column_text(st, 1) : "");
    double *q = NULL;
    const void *b = sqlite3_column_blob(st, 2);
    size_t len = (size_t)sqlite3_column_bytes(st, 2);
    if (b && blob_count(b, len, 8) == NF * 13) {
        q = malloc(NF * 13 * sizeof *q);
        assert_non_null(q);
        assert_int_equal(blob_decode(b, len, NF * 13, q), BLOB_OK);
    }
    sqlite3_finalize(st);
    return q;
}

/* Largest |stored - analytic| over the ten angles and frames from..to-1 (rad). */
static double worst_angle(const double *q, size_t from, size_t to, int *which)
{
    double worst = 0;
    for (size_t i = from; i < to; i++) {
        double a[10];
        angles(i, a);
        for (int k = 0; k < 10; k++) {
            double d = fabs(q[i * 13 + 3 + (size_t)k] - a[k]);
            if (!(d <= worst)) {
                worst = d;
                *which = k;
            }
        }
    }
    return worst;
}

static void check_trial(const char *name, int xright, int left, const char *axes, double filter_hz, double tol,
                        int expect_match)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.c3d", tmpdir, name);
    write_trial(path, xright, left);
    sqlite3 *db = fresh(name);
    import_file(db, path);
    char sql[512];
    snprintf(sql, sizeof sql, "UPDATE model_param SET text_value = '%s' WHERE name = 'pose_axes'", axes);
    exec(db, sql);
    snprintf(sql, sizeof sql, "UPDATE model_param SET value = %g WHERE name = 'filter_cutoff_hz'", filter_hz);
    exec(db, sql);
    if (left) {
        exec(db, "INSERT INTO pitcher(code, throws) VALUES ('LHP', 'L')");
        exec(db, "INSERT INTO session(pitcher_id, date) VALUES (1, '2026-01-02')");
        exec(db, "UPDATE trial SET session_id = 1");
    }
    compute_ok(db);
    char status[400];
    double *q = stored_q(db, status, sizeof status);
    if (!q)
        fail_msg("%s: no kinematics: %s", name, status);
    int which = -1;
    double w = worst_angle(q, 10, NF - 10, &which);
    if (expect_match && !(w <= tol))
        fail_msg("%s: angle %d off by %.3g deg (tolerance %.3g deg)", name, which, w / DEG, tol / DEG);
    if (!expect_match && !(w > 10 * DEG))
        fail_msg("%s: the wrong axis convention still matched (%.3g deg)", name, w / DEG);
    free(q);
    if (expect_match) {
        /* Lengths from the pose origins; the GHJC note; no GHJC method (neither fitted nor offset). */
        sqlite3_stmt *st;
        assert_int_equal(sqlite3_prepare_v2(db,
                                            "SELECT L4_m, L5_m, L7_m, ghjc_method IS NULL, ghjc_note FROM "
                                            "trial_kinematics WHERE trial_id = 1",
                                            -1, &st, NULL),
                         SQLITE_OK);
        assert_int_equal(sqlite3_step(st), SQLITE_ROW);
        KT_NEAR(sqlite3_column_double(st, 0), 0.295, 2e-4);
        KT_NEAR(sqlite3_column_double(st, 1), 0.262, 2e-4);
        KT_NEAR(sqlite3_column_double(st, 2), 0.20, 1e-12); /* pose_hand_length_m */
        assert_int_equal(sqlite3_column_int(st, 3), 1);
        assert_non_null(strstr((const char *)sqlite3_column_text(st, 4), "upper-arm pose"));
        sqlite3_finalize(st);
    }
    sqlite3_close(db);
}

static void test_exact_without_filter(void **state)
{
    (void)state;
    check_trial("exact", 0, 0, "model", 0, 2e-5, 1);
}

static void test_filtered(void **state)
{
    (void)state;
    check_trial("filtered", 0, 0, "model", 15, 0.1 * DEG, 1);
}

static void test_xright_convention(void **state)
{
    (void)state;
    check_trial("xright", 1, 0, "xright_yanterior_zproximal", 0, 2e-5, 1);
    check_trial("xright_as_model", 1, 0, "model", 0, 0, 0);
}

static void test_left_handed(void **state)
{
    (void)state;
    check_trial("left", 0, 1, "model", 0, 2e-5, 1);
}

/* The poses are stored on import: 13 floats per frame, origins in metres. */
static void test_stored_poses(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/stored.c3d", tmpdir);
    write_trial(path, 0, 0);
    sqlite3 *db = fresh("stored");
    import_file(db, path);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT label, n_valid, samples FROM segment_pose WHERE trial_id = 1 "
                                            "AND idx = 1",
                                        -1, &st, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_string_equal((const char *)sqlite3_column_text(st, 0), "r_uarm_4X4");
    assert_int_equal(sqlite3_column_int(st, 1), NF);
    float b[NF * 13];
    assert_int_equal(blob_decode_f32(sqlite3_column_blob(st, 2), (size_t)sqlite3_column_bytes(st, 2), NF * 13, b),
                     BLOB_OK);
    pose p[NSEG];
    poses_at(37, p);
    for (int k = 0; k < 3; k++) {
        KT_NEAR(b[13 * 37 + 9 + k], p[1].o[k], 1e-6);
        KT_NEAR(b[13 * 37 + 6 + k], p[1].R.m[3 * k + 2], 1e-6);
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
}

static void test_dynamics(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/dyn.c3d", tmpdir);
    write_trial(path, 0, 0);
    sqlite3 *db = fresh("dyn");
    import_file(db, path);
    exec(db, "INSERT INTO pitcher(code, throws) VALUES ('RHP', 'R')");
    exec(db, "INSERT INTO session(pitcher_id, date) VALUES (1, '2026-01-02')");
    exec(db, "UPDATE trial SET session_id = 1");
    exec(db, "INSERT INTO anthropometrics(pitcher_id, mass_kg, height_m, source) VALUES (1, 88.5, 1.88, 'test')");
    compute_ok(db);
    compute_dyn_options o = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .jobs = 1, .msg = quiet()};
    compute_dyn_stats st;
    pl_err err;
    pl_clear(&err);
    if (compute_dyn_run(db, &o, &st, &err) != PL_OK)
        fail_msg("dynamics: %s", err.msg);
    assert_int_equal(st.computed, 2);
    assert_int_equal(st.failed, 0);
    compute_dyn_columns *c = NULL;
    assert_int_equal(compute_dyn_export_columns(db, 1, "newton", &c, &err), PL_OK);
    assert_int_equal(c->nframes, NF);
    for (size_t i = 0; i < NF; i++)
        for (size_t k = 0; k < 10; k++)
            assert_true(isfinite(c->values[i * c->ncol + k]));
    compute_dyn_columns_free(c);
    sqlite3_close(db);
}

/* ---- the public Theia3D example -------------------------------------------------------- */

static float lef(const unsigned char *p)
{
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, 4);
    return f;
}

static void test_theia_example(void **state)
{
    (void)state;
    const char *path = "../shared/data/c3d/ezc3d-testfiles/C3DRotationExample.c3d";
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        print_message("skipped: %s not found\n", path);
        skip();
    }
    unsigned char *b = malloc(600000);
    size_t n = fread(b, 1, 600000, fp);
    fclose(fp);
    assert_true(n > 6 * 512);
    /* Frame 100: ROTATION:DATA_START is block 6, 21 poses of 17 floats; r_uarm is pose 16,
     * r_larm 17, r_hand 18.  The elbow angle is the angle between the upper arm's long axis
     * (its pose z) and EJC - WJC. */
    const unsigned char *base = b + 5 * 512 + (size_t)(100 * 21) * 17 * 4;
    double zu[3], e[3], w[3];
    for (int k = 0; k < 3; k++) {
        zu[k] = lef(base + (16 * 17 + 8 + k) * 4);
        e[k] = lef(base + (17 * 17 + 12 + k) * 4);
        w[k] = lef(base + (18 * 17 + 12 + k) * 4);
    }
    double d[3] = {e[0] - w[0], e[1] - w[1], e[2] - w[2]};
    double nd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double expect = acos((zu[0] * d[0] + zu[1] * d[1] + zu[2] * d[2]) / nd);
    free(b);

    sqlite3 *db = fresh("theia");
    import_file(db, path);
    exec(db, "UPDATE model_param SET text_value = 'xright_yanterior_zproximal' WHERE name = 'pose_axes'");
    exec(db, "UPDATE model_param SET value = 0 WHERE name = 'filter_cutoff_hz'");
    compute_kin_options o = {.force = 1, .jobs = 1, .msg = quiet()};
    compute_kin_stats st;
    pl_err err;
    assert_int_equal(compute_kin(db, &o, &st, &err), PL_OK);
    sqlite3_stmt *q;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT frames, q FROM trial_kinematics WHERE trial_id = 1", -1, &q, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(q), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(q, 0), 340);
    double qv[340 * 13];
    assert_int_equal(blob_decode(sqlite3_column_blob(q, 1), (size_t)sqlite3_column_bytes(q, 1), 340 * 13, qv), BLOB_OK);
    double flex = qv[100 * 13 + 9];
    /* The hinge projection leaves out the small out-of-plane part, which is 0 here (the
     * vendor's elbow has one flexion axis). */
    KT_NEAR(flex, expect, 1e-4);
    sqlite3_finalize(q);
    sqlite3_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_without_filter), cmocka_unit_test(test_filtered),
        cmocka_unit_test(test_xright_convention),    cmocka_unit_test(test_left_handed),
        cmocka_unit_test(test_stored_poses),         cmocka_unit_test(test_dynamics),
        cmocka_unit_test(test_theia_example),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
