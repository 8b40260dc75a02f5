/* test_poi_body.c - the lead knee, the centre of gravity and Table 4b's contrasts through the
 * real stages: a noise-free, gap-free synthetic cohort (src/synth: four pitchers, two of them
 * left-handed, fastballs and curveballs, every marker of the Appendix B set) is imported and
 * computed with the marker filter off, so the kinematics stage sees the stored samples as they
 * are.  Then:
 *   - the stored lead-knee flexion at foot plant and release, the lead hip's angles at foot
 *     plant and the rear hip's at release, and the centre-of-gravity velocity at peak knee height, equal what kin/com.h (tested against closed forms in test_com) gives
 *     on the markers read back here, mirrored here for the left-handers (y negated, L and R
 *     swapped: their lead leg is labelled R), with the model_param constants and the stored
 *     GHJC path: the stage hands the leaf the right markers of the right side;
 *   - poi_lower_body is trial_lower_body in OBP's units;
 *   - each Table 4b plan step's contrast FF - CB equals the difference of the two pitch types'
 *     means: in a balanced design (every pitcher throws each type equally often) the mixed
 *     model's fixed-effect estimate is the within-pitcher difference of means, whatever the
 *     variance components. */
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
#include "base/db.h"
#include "compute/compute_kin.h"
#include "fit/fit_plan.h"
#include "ingest/ingest.h"
#include "kin/com.h"
#include "kin/lower.h"
#include "kin_testutil.h"
#include "synth/synth.h"

static char tmpdir[256];
static sqlite3 *db;

static FILE *quiet(void)
{
    static FILE *devnull;
    if (!devnull)
        devnull = fopen("/dev/null", "w");
    return devnull;
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_poi_body_XXXXXX");
    if (!mkdtemp(tmpdir))
        return -1;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 4;
    o.type_mask = 1u << SYNTH_FF | 1u << SYNTH_CB;
    o.pitches = 2;
    o.seed = 23;
    o.noise_m = 0;
    o.gap_probability = 0;
    o.left_fraction = 0.5;
    o.threads = 1;
    synth_cohort *c;
    synth_error se;
    if (synth_cohort_alloc(&o, &c, &se))
        return -1;
    synth_summary sum;
    int rc = synth_cohort_write(c, tmpdir, &sum, &se);
    synth_cohort_free(c);
    if (rc)
        return -1;
    char path[512];
    snprintf(path, sizeof path, "%s/t.db", tmpdir);
    pl_err err;
    if (db_open(path, DB_OPEN_CREATE, &db, &err))
        return -1;
    size_t n;
    snprintf(path, sizeof path, "%s/subjects.csv", tmpdir);
    if (ingest_subjects_csv(db, path, &n, &err))
        return -1;
    snprintf(path, sizeof path, "%s/trials.csv", tmpdir);
    if (ingest_trials_csv(db, path, &n, &err))
        return -1;
    snprintf(path, sizeof path, "%s/c3d", tmpdir);
    char *paths[] = {path};
    ingest_options io = {.msg = quiet(), .jobs = 1};
    ingest_stats ist;
    if (ingest_c3d(db, paths, 1, &io, &ist, &err))
        return -1;
    if (db_exec(db, "UPDATE model_param SET value = 0 WHERE name = 'filter_cutoff_hz'", "filter off", &err))
        return -1;
    compute_kin_options ko = {.jobs = 1, .msg = quiet()};
    compute_kin_stats kst;
    if (compute_kin(db, &ko, &kst, &err))
        return -1;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    db_close(db);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd);
}

static double q_double(const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    if (sqlite3_step(st) != SQLITE_ROW)
        fail_msg("%s: no row", sql);
    double v = sqlite3_column_type(st, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

/* A stored series (src/base/blob.h) of column 0 of sql as doubles (malloc'd), *n values;
 * NULL when sql has no row. */
static double *series(const char *sql, size_t bytes_per_value, size_t *n)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return NULL;
    }
    const void *b = sqlite3_column_blob(st, 0);
    size_t len = (size_t)sqlite3_column_bytes(st, 0);
    *n = blob_count(b, len, bytes_per_value);
    assert_true(*n != (size_t)-1);
    double *v = malloc((*n ? *n : 1) * sizeof *v);
    assert_non_null(v);
    assert_int_equal(blob_decode(b, len, *n, v), BLOB_OK);
    sqlite3_finalize(st);
    return v;
}

/* Marker `name` of the right-arm view at frame i of trial id: the file's own label for a
 * right-hander; for a left-hander the mirror label (L <-> R) with y negated. */
static void marker(long long id, int left, const char *name, size_t i, double p[3])
{
    char label[16], sql[200];
    snprintf(label, sizeof label, "%s", name);
    if (left && (label[0] == 'L' || label[0] == 'R') && strcmp(label, "LSHO") != 0)
        label[0] = label[0] == 'L' ? 'R' : 'L';
    if (left && !strcmp(name, "LSHO"))
        snprintf(label, sizeof label, "RSHO");
    snprintf(sql, sizeof sql, "SELECT samples FROM marker WHERE trial_id = %lld AND bare_label = '%s'", id, label);
    size_t n;
    double *v = series(sql, 4, &n);
    assert_non_null(v);
    assert_true(4 * i + 3 < n);
    assert_true(v[4 * i + 3] >= 0);
    p[0] = v[4 * i];
    p[1] = left ? -v[4 * i + 1] : v[4 * i + 1];
    p[2] = v[4 * i + 2];
    free(v);
}

static kin_com_params params(void)
{
    kin_com_params p;
    memset(&p, 0, sizeof p);
    for (size_t i = 0; i < kin_com_param_count(); i++) {
        char sql[200];
        snprintf(sql, sizeof sql, "SELECT value FROM model_param WHERE name = '%s'", kin_com_param_name(i));
        *kin_com_param_slot(&p, i) = q_double(sql);
    }
    return p;
}

static double knee_at(long long id, int left, const kin_com_params *p, size_t i)
{
    double la[3], ra[3], lp[3], rp[3], th[3], kn[3], tb[3], an[3], hl[3], hr[3], kl[3], al[3], f;
    marker(id, left, "LASI", i, la);
    marker(id, left, "RASI", i, ra);
    marker(id, left, "LPSI", i, lp);
    marker(id, left, "RPSI", i, rp);
    marker(id, left, "LTHI", i, th);
    marker(id, left, "LKNE", i, kn);
    marker(id, left, "LTIB", i, tb);
    marker(id, left, "LANK", i, an);
    assert_int_equal(kin_com_hjc(la, ra, lp, rp, p, hl, hr), KIN_COM_OK);
    assert_int_equal(kin_com_chord(hl, th, kn, p->knee_offset_m, kl), KIN_COM_OK);
    assert_int_equal(kin_com_chord(kl, tb, an, p->ankle_offset_m, al), KIN_COM_OK);
    assert_int_equal(kin_com_knee_flexion(hl, kl, al, kn, 1, &f), KIN_COM_OK);
    return f;
}

/* Hip angles of the lead (leg 0) or rear (leg 1) thigh at frame i. */
static void hip_at(long long id, int left, const kin_com_params *p, size_t i, int leg, double ang[3])
{
    double la[3], ra[3], lp[3], rp[3], th[3], kn[3], hl[3], hr[3], k[3];
    marker(id, left, "LASI", i, la);
    marker(id, left, "RASI", i, ra);
    marker(id, left, "LPSI", i, lp);
    marker(id, left, "RPSI", i, rp);
    marker(id, left, leg ? "RTHI" : "LTHI", i, th);
    marker(id, left, leg ? "RKNE" : "LKNE", i, kn);
    assert_int_equal(kin_com_hjc(la, ra, lp, rp, p, hl, hr), KIN_COM_OK);
    assert_int_equal(kin_com_chord(leg ? hr : hl, th, kn, p->knee_offset_m, k), KIN_COM_OK);
    kin_frames_frame pf, tf;
    assert_int_equal(kin_lower_pelvis(la, ra, lp, rp, NULL, &pf), KIN_LOWER_OK);
    assert_int_equal(kin_com_thigh(leg ? hr : hl, k, kn, !leg, &tf), KIN_COM_OK);
    assert_int_equal(kin_com_hip(pf.R, tf.R, !leg, ang), KIN_COM_OK);
}

/* The centre of mass along the throw (+X in the synth's lab) at frame i. */
static double com_x(long long id, int left, const kin_com_params *p, const double *ghjc, size_t i)
{
    static const char *const names[] = {"LASI", "RASI", "LPSI", "RPSI", "LTHI", "LKNE", "LTIB", "LANK",
                                        "RTHI", "RKNE", "LFHD", "RFHD", "LBHD", "RBHD", "CLAV", "C7",
                                        "T10",  "RELB", "REMP", "RWRA", "RWRB", "RFIN", "LSHO", "LELB",
                                        "LWRA", "LWRB", "LFIN", "RANK", "LHEE", "RHEE", "LTOE", "RTOE"};
    enum { NN = sizeof names / sizeof names[0] };
    double m[NN][3];
    for (int k = 0; k < NN; k++)
        marker(id, left, names[k], i, m[k]);
    double hl[3], hr[3], kl[3], kr[3], c[3];
    assert_int_equal(kin_com_hjc(m[0], m[1], m[2], m[3], p, hl, hr), KIN_COM_OK);
    assert_int_equal(kin_com_chord(hl, m[4], m[5], p->knee_offset_m, kl), KIN_COM_OK);
    assert_int_equal(kin_com_chord(hr, m[8], m[9], p->knee_offset_m, kr), KIN_COM_OK);
    kin_com_points pt = {.head = {m[10], m[11], m[12], m[13]}, .clav = m[14], .c7 = m[15], .t10 = m[16],
                         .hjc_l = hl, .hjc_r = hr, .kjc_l = kl, .kjc_r = kr, .ank_l = m[7], .ank_r = m[27],
                         .hee_l = m[28], .hee_r = m[29], .toe_l = m[30], .toe_r = m[31], .ghjc = ghjc + 3 * i,
                         .relb = m[17], .remp = m[18], .rwra = m[19], .rwrb = m[20], .rfin = m[21], .lsho = m[22],
                         .lelb = m[23], .lwra = m[24], .lwrb = m[25], .lfin = m[26]};
    assert_int_equal(kin_com_body(&pt, p, c), KIN_COM_OK);
    return c[0];
}

static void test_wiring(void **state)
{
    (void)state;
    kin_com_params p = params();
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db,
                                        "SELECT b.trial_id, pi.throws = 'L', b.fp_frame, br.frame, pkh.frame, k.rate_hz, "
                                        "b.lead_knee_flexion_fp, b.lead_knee_flexion_br, b.cog_velocity_pkh_mps, "
                                        "b.lead_knee_extension_fp_br, b.cog_velocity_max_mps, "
                                        "b.lead_hip_flexion_fp, b.lead_hip_abduction_fp, b.lead_hip_internal_rotation_fp, "
                                        "b.rear_hip_flexion_br, b.rear_hip_abduction_br, b.rear_hip_internal_rotation_br "
                                        "FROM trial_lower_body b JOIN trial t ON t.id = b.trial_id "
                                        "JOIN session s ON s.id = t.session_id JOIN pitcher pi ON pi.id = s.pitcher_id "
                                        "JOIN trial_kinematics k ON k.trial_id = b.trial_id "
                                        "JOIN trial_event br ON br.trial_id = b.trial_id AND br.event = 'BR' "
                                        "JOIN trial_event pkh ON pkh.trial_id = b.trial_id AND pkh.event = 'PKH' "
                                        "ORDER BY b.trial_id",
                                        -1, &st, NULL),
                     SQLITE_OK);
    int trials = 0, lefties = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(st, 0);
        int left = sqlite3_column_int(st, 1);
        size_t fp = (size_t)sqlite3_column_int64(st, 2), br = (size_t)sqlite3_column_int64(st, 3);
        size_t pkh = (size_t)sqlite3_column_int64(st, 4);
        double rate = sqlite3_column_double(st, 5);
        for (int c = 6; c <= 16; c++)
            assert_int_equal(sqlite3_column_type(st, c), SQLITE_FLOAT);
        double kf = knee_at(id, left, &p, fp), kb = knee_at(id, left, &p, br);
        KT_NEAR(sqlite3_column_double(st, 6), kf, 1e-9);
        KT_NEAR(sqlite3_column_double(st, 7), kb, 1e-9);
        KT_NEAR(sqlite3_column_double(st, 9), kf - kb, 1e-9);
        double hl[3], hr[3];
        hip_at(id, left, &p, fp, 0, hl);
        hip_at(id, left, &p, br, 1, hr);
        for (int k = 0; k < 3; k++) {
            KT_NEAR(sqlite3_column_double(st, 11 + k), hl[k], 1e-9);
            KT_NEAR(sqlite3_column_double(st, 14 + k), hr[k], 1e-9);
        }
        char sql[160];
        snprintf(sql, sizeof sql, "SELECT ghjc FROM trial_kinematics WHERE trial_id = %lld", id);
        size_t ng;
        double *g = series(sql, 8, &ng);
        assert_non_null(g);
        assert_true(pkh >= 1 && 3 * (pkh + 2) <= ng);
        /* the GHJC path is stored on the derived series' grid (base/blob.h: a rounding of at
         * most 2^-17 of each column's largest magnitude), the stage used it in double: the
         * central difference carries two such roundings times rate / 2 */
        double gmax = 0;
        for (size_t k = 0; k < ng; k++)
            gmax = fmax(gmax, fabs(g[k]));
        double v = (com_x(id, left, &p, g, pkh + 1) - com_x(id, left, &p, g, pkh - 1)) * rate / 2;
        KT_NEAR(sqlite3_column_double(st, 8), v, 1e-6 + 7.63e-6 * gmax * rate);
        free(g);
        /* a pitcher's centre of gravity moves toward the plate at a few metres a second */
        double vmax = sqlite3_column_double(st, 10);
        assert_true(vmax > 1.5 && vmax < 5.0);
        trials++;
        lefties += left;
    }
    sqlite3_finalize(st);
    assert_int_equal(trials, 16);
    assert_true(lefties > 0 && lefties < trials);
    /* poi_lower_body presents them in OBP's units */
    const double deg = 57.29577951308232;
    KT_NEAR(q_double("SELECT max(abs(v.lead_knee_extension_angular_velo_br - b.lead_knee_extension_velocity_br_rps * 57.29577951308232)"
                     " + abs(v.lead_knee_extension_from_fp_to_br - b.lead_knee_extension_fp_br * 57.29577951308232)"
                     " + abs(v.max_cog_velo_x - b.cog_velocity_max_mps) + abs(v.cog_velo_pkh - b.cog_velocity_pkh_mps)"
                     " + abs(v.torso_rotation_min - b.torso_rotation_min * 57.29577951308232)"
                     " + abs(v.lead_knee_extension_angular_velo_max - b.lead_knee_extension_velocity_max_rps * 57.29577951308232))"
                     " FROM poi_lower_body v JOIN trial_lower_body b ON b.trial_id = v.trial_id"),
            0.0, 1e-9);
    /* the counter-rotation is the least trunk rotation up to foot plant */
    long long id = (long long)q_double("SELECT min(trial_id) FROM trial_lower_body");
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT q FROM trial_kinematics WHERE trial_id = %lld", id);
    size_t nq;
    double *q = series(sql, 8, &nq);
    assert_non_null(q);
    snprintf(sql, sizeof sql, "SELECT fp_frame FROM trial_lower_body WHERE trial_id = %lld", id);
    size_t fp = (size_t)q_double(sql);
    double rmin = INFINITY, qmax = 0;
    for (size_t i = 0; i <= fp; i++)
        rmin = fmin(rmin, q[13 * i + 5]);
    for (size_t i = 0; 13 * i + 5 < nq; i++)
        qmax = fmax(qmax, fabs(q[13 * i + 5]));
    free(q);
    snprintf(sql, sizeof sql, "SELECT torso_rotation_min FROM poi_lower_body WHERE trial_id = %lld", id);
    /* q is stored on its grid (base/blob.h): at most 2^-17 of the column's largest magnitude */
    KT_NEAR(q_double(sql), rmin * deg, 1e-5 + 7.63e-6 * qmax * deg);
}

/* Table 4b's steps on the balanced cohort: FF - CB is the difference of the types' means. */
static void test_contrasts(void **state)
{
    (void)state;
    pl_err err;
    fit_plan_step *steps = calloc(FIT_PLAN_MAX_STEPS, sizeof *steps);
    assert_non_null(steps);
    size_t n = 0;
    assert_int_equal(fit_plan_builtin(steps, FIT_PLAN_MAX_STEPS, &n, &err), PL_OK);
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (!strncmp(steps[i].label, "t4b_", 4))
            steps[k++] = steps[i];
    assert_true(k >= 60);
    assert_int_equal(fit_plan_prepare(db, NULL, NULL, &err), PL_OK);
    fit_plan_stats fst;
    int rc = fit_plan_run(db, steps, k, NULL, quiet(), &fst, &err);
    assert_true(rc == PL_OK || rc == PL_EPARTIAL);
    assert_true(fst.run >= 30);
    int checked = 0;
    for (size_t i = 0; i < k; i++) {
        char sql[600];
        snprintf(sql, sizeof sql, "SELECT count(*) FROM report_compare_pair WHERE label = '%s'", steps[i].label);
        if (q_double(sql) == 0)
            continue;
        snprintf(sql, sizeof sql,
                 "SELECT (SELECT avg(%s) FROM report_poi_dataset WHERE pitch_type = 'FF') - "
                 "(SELECT avg(%s) FROM report_poi_dataset WHERE pitch_type = 'CB')",
                 steps[i].outcome, steps[i].outcome);
        double want = q_double(sql);
        snprintf(sql, sizeof sql,
                 "SELECT CASE contrast WHEN 'FF - CB' THEN estimate WHEN 'CB - FF' THEN -estimate END "
                 "FROM report_compare_pair WHERE label = '%s'", steps[i].label);
        double got = q_double(sql);
        KT_NEAR(got, want, 1e-6 * fmax(1.0, fabs(want)));
        checked++;
    }
    assert_true(checked >= 30);
    /* and the table views show them beside the level rows */
    assert_true(q_double("SELECT count(*) FROM report_poi WHERE contrast IS NOT NULL") >= 20);
    assert_true(q_double("SELECT count(*) FROM report_poi_lower_body WHERE contrast IS NOT NULL AND "
                         "quantity LIKE 'max_cog_velo_x%'") == 1);
    assert_true(q_double("SELECT count(*) FROM report_poi_lower_body WHERE quantity LIKE 'rear_grf%'") == 0);
    free(steps);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wiring),
        cmocka_unit_test(test_contrasts),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
