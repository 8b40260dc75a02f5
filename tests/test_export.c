/* test_export.c - the export stage (src/export/export.c) and `c3d write-events` (src/ingest/c3d_events.c)
 * on a synthetic cohort (src/synth) imported and computed through the real stages.
 *
 * Every exported value is read back by parsers written here (comma and tab splitting, the
 * C3D parameter records walked by hand) and compared with what the database holds, read
 * with SQL in this file and decoded from its BLOBs here:
 *   - the long CSV of two trials (one left-handed): every kinematics value of every frame,
 *     the metadata columns, the events and % of cycle; no column that is empty in every row
 *     unless --all-columns; with several trials a missing one is left out (PL_EPARTIAL);
 *   - --cycle: every value of `cycle` (degrees), `cycle_moment` and `cycle_load` (with the
 *     field's five load names);
 *   - .trc: every marker sample (mm) and the header keys;
 *   - .mot: every coordinate; .sto: every net moment;
 *   - export_view_trials over a view, and its errors;
 *   - write-events: the copy's EVENT group (labels, contexts, times) and every point sample
 *     and analog value against the original file. */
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
#include "c3d.h"
#include "ingest/c3d_events.h"
#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/db.h"
#include "export/export.h"
#include "ingest/ingest.h"
#include "synth/synth.h"

#define PI 3.14159265358979323846
#define RAD2DEG (180.0 / PI)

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
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_export_XXXXXX");
    if (!mkdtemp(tmpdir))
        return -1;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 2;
    o.type_mask = 1u << SYNTH_FF;
    o.pitches = 1;
    o.seed = 11;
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
    compute_kin_options ko = {.jobs = 1, .msg = quiet()};
    compute_kin_stats kst;
    if (compute_kin(db, &ko, &kst, &err))
        return -1;
    compute_dyn_options dyo = {.models = COMPUTE_DYN_LAGRANGE, .jobs = 1, .msg = quiet()};
    compute_dyn_stats dst;
    if (compute_dyn_run(db, &dyo, &dst, &err))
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

/* ---- helpers ---------------------------------------------------------------------------- */

static long long q_int(const char *sql)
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

static float f32(const unsigned char *b)
{
    uint32_t u = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
    float f;
    memcpy(&f, &u, 4);
    return f;
}

/* A stored series (src/base/blob.h) as doubles (malloc'd), *n values. */
static double *blob64(const char *sql, size_t *n)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    if (sqlite3_step(st) != SQLITE_ROW)
        fail_msg("%s: no row", sql);
    const void *b = sqlite3_column_blob(st, 0);
    size_t len = (size_t)sqlite3_column_bytes(st, 0);
    *n = blob_count(b, len, 8);
    assert_true(*n != (size_t)-1);
    double *v = malloc((*n ? *n : 1) * sizeof *v);
    assert_non_null(v);
    assert_int_equal(blob_decode(b, len, *n, v), BLOB_OK);
    sqlite3_finalize(st);
    return v;
}

typedef struct text {
    char *buf;
    size_t len;
} text;

static FILE *open_text(text *t) { return open_memstream(&t->buf, &t->len); }

/* Lines of s, modified in place. */
static size_t split_lines(char *s, char ***out)
{
    size_t n = 0, cap = 1024;
    char **l = malloc(cap * sizeof *l);
    while (*s) {
        if (n == cap)
            l = realloc(l, (cap *= 2) * sizeof *l);
        l[n++] = s;
        char *nl = strchr(s, '\n');
        if (!nl)
            break;
        *nl = 0;
        s = nl + 1;
    }
    *out = l;
    return n;
}

/* Fields of line separated by sep (no quoting in the numeric exports), modified in place. */
static size_t split_fields(char *line, char sep, char **f, size_t max)
{
    size_t n = 0;
    for (;;) {
        if (n == max)
            fail_msg("more than %zu fields", max);
        f[n++] = line;
        char *c = strchr(line, sep);
        if (!c)
            return n;
        *c = 0;
        line = c + 1;
    }
}

static long col_of(char **h, size_t n, const char *name)
{
    for (size_t c = 0; c < n; c++)
        if (!strcmp(h[c], name))
            return (long)c;
    return -1;
}

static void near(double got, double want, double tol, const char *what, size_t row)
{
    if (isnan(want) && isnan(got))
        return;
    if (!(fabs(got - want) <= tol * (1 + fabs(want))))
        fail_msg("%s row %zu: %.12g, expected %.12g", what, row, got, want);
}

static double num(const char *s) { return *s ? strtod(s, NULL) : NAN; }

/* ---- CSV ------------------------------------------------------------------------------ */

static const char *const angles[10] = {"trunk_tilt",   "trunk_lean",    "trunk_rotation",        "gh_abduction",
                                       "gh_horizontal_abduction", "gh_rotation", "elbow_flexion", "wrist_flexion",
                                       "wrist_ulnar_deviation",   "wrist_pronation"};

static void test_long_csv(void **state)
{
    (void)state;
    long long ids[2] = {1, 3};
    export_options o = {.trials = ids, .n_trials = 2, .msg = quiet()};
    text t = {0};
    FILE *m = open_text(&t);
    pl_err err;
    assert_int_equal(export_csv(db, &o, m, &err), PL_OK);
    fclose(m);
    char **l;
    size_t nl = split_lines(t.buf, &l);
    char *h[512];
    size_t nh = split_fields(l[0], ',', h, 512);
    assert_string_equal(h[0], "trial_id");
    long c_pitcher = col_of(h, nh, "pitcher"), c_frame = col_of(h, nh, "frame"), c_time = col_of(h, nh, "time_s");
    long c_pct = col_of(h, nh, "pct_cycle"), c_event = col_of(h, nh, "event"), c_mer = col_of(h, nh, "mer_frame");
    long c_throws = col_of(h, nh, "throws"), c_type = col_of(h, nh, "pitch_type");
    assert_true(c_pitcher > 0 && c_frame > 0 && c_time > 0 && c_pct > 0 && c_event > 0 && c_mer > 0 && c_throws > 0);
    size_t rows = 0;
    unsigned char any[512] = {0};
    for (int k = 0; k < 2; k++) {
        char sql[256];
        snprintf(sql, sizeof sql, "SELECT q FROM trial_kinematics WHERE trial_id = %lld", ids[k]);
        size_t nq;
        double *q = blob64(sql, &nq);
        snprintf(sql, sizeof sql, "SELECT qd FROM trial_kinematics WHERE trial_id = %lld", ids[k]);
        size_t nqd;
        double *qd = blob64(sql, &nqd);
        size_t nf = nq / 13;
        snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'FC'", ids[k]);
        long long fc = q_int(sql);
        snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'MIR'", ids[k]);
        long long mir = q_int(sql);
        snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = %lld AND event = 'MER'", ids[k]);
        long long mer = q_int(sql);
        snprintf(sql, sizeof sql, "SELECT point_rate FROM trial WHERE id = %lld", ids[k]);
        double rate = (double)q_int(sql);
        snprintf(sql, sizeof sql,
                 "SELECT p.throws = 'L' FROM trial t JOIN session s ON s.id = t.session_id JOIN pitcher p ON "
                 "p.id = s.pitcher_id WHERE t.id = %lld",
                 ids[k]);
        int left = (int)q_int(sql);
        for (size_t i = 0; i < nf; i++) {
            char *f[512];
            size_t n = split_fields(l[1 + rows], ',', f, 512);
            assert_int_equal(n, nh);
            for (size_t c = 0; c < n; c++)
                any[c] |= *f[c] != 0;
            assert_int_equal(atoll(f[0]), ids[k]);
            assert_string_equal(f[c_throws], left ? "L" : "R");
            assert_string_equal(f[c_type], "FF");
            assert_int_equal(atoll(f[c_frame]), (long long)i);
            near(num(f[c_time]), (double)i / rate, 1e-9, "time_s", rows);
            /* The synthetic cohort uses linear registration: pct is linear in the frame. */
            near(num(f[c_pct]), 100.0 * ((double)i - (double)fc) / (double)(mir - fc), 1e-7, "pct_cycle", rows);
            assert_int_equal(atoll(f[c_mer]), mer);
            /* The event cell names every trial_event row on the frame. */
            char esql[300];
            snprintf(esql, sizeof esql,
                     "SELECT coalesce(group_concat(event, '+'), '') FROM (SELECT event FROM trial_event WHERE "
                     "trial_id = %lld AND frame = %zu ORDER BY time_s, event)",
                     ids[k], i);
            sqlite3_stmt *es;
            assert_int_equal(sqlite3_prepare_v2(db, esql, -1, &es, NULL), SQLITE_OK);
            assert_int_equal(sqlite3_step(es), SQLITE_ROW);
            assert_string_equal(f[c_event], (const char *)sqlite3_column_text(es, 0));
            sqlite3_finalize(es);
            if ((long long)i == mer)
                assert_non_null(strstr(f[c_event], "MER"));
            for (int c = 0; c < 3; c++) {
                char name[32];
                snprintf(name, sizeof name, "trunk_%c_m", "xyz"[c]);
                long cc = col_of(h, nh, name);
                near(num(f[cc]), q[i * 13 + (size_t)c], 1e-8, name, rows);
            }
            for (int a = 0; a < 10; a++) {
                char name[64];
                snprintf(name, sizeof name, "%s_deg", angles[a]);
                long cc = col_of(h, nh, name);
                assert_true(cc > 0);
                near(num(f[cc]), q[i * 13 + 3 + (size_t)a] * RAD2DEG, 1e-8, name, rows);
                snprintf(name, sizeof name, "%s_vel_dps", angles[a]);
                cc = col_of(h, nh, name);
                near(num(f[cc]), qd[i * 13 + 3 + (size_t)a] * RAD2DEG, 1e-8, name, rows);
            }
            rows++;
        }
        free(q);
        free(qd);
    }
    assert_int_equal(nl, rows + 1);
    /* No column is empty in every row; the moment columns of the stored dynamics are there. */
    for (size_t c = 0; c < nh; c++)
        if (!any[c])
            fail_msg("column %s is empty in every row", h[c]);
    assert_true(col_of(h, nh, "gh_rotation_net_nm") > 0);
    assert_true(col_of(h, nh, "elbow_flexion_biceps_nm") > 0);
    assert_true(col_of(h, nh, "gh_rotation_biceps_nm") < 0); /* the biceps spans only the elbow */
    free(l);
    free(t.buf);

    /* --all-columns keeps them. */
    o.all_columns = 1;
    t = (text){0};
    m = open_text(&t);
    assert_int_equal(export_csv(db, &o, m, &err), PL_OK);
    fclose(m);
    char *nl2 = strchr(t.buf, '\n');
    *nl2 = 0;
    assert_non_null(strstr(t.buf, ",gh_rotation_biceps_nm,"));
    free(t.buf);

    /* A trial without kinematics in a list is left out; alone it is an error. */
    long long bad[2] = {1, 99};
    export_options ob = {.trials = bad, .n_trials = 2, .msg = quiet()};
    t = (text){0};
    m = open_text(&t);
    assert_int_equal(export_csv(db, &ob, m, &err), PL_EPARTIAL);
    fclose(m);
    free(t.buf);
    ob.trials = &bad[1];
    ob.n_trials = 1;
    t = (text){0};
    m = open_text(&t);
    assert_int_equal(export_csv(db, &ob, m, &err), PL_ENOTFOUND);
    fclose(m);
    free(t.buf);
    ob.model = "euler";
    m = open_text(&t);
    assert_int_equal(export_csv(db, &ob, m, &err), PL_EUSAGE);
    fclose(m);
    free(t.buf);
}

static void test_cycle_csv(void **state)
{
    (void)state;
    long long id = 1;
    export_options o = {.trials = &id, .n_trials = 1, .cycle = 1, .msg = quiet()};
    text t = {0};
    FILE *m = open_text(&t);
    pl_err err;
    assert_int_equal(export_csv(db, &o, m, &err), PL_OK);
    fclose(m);
    char **l;
    size_t nl = split_lines(t.buf, &l);
    long long points = q_int("SELECT count(*) FROM cycle WHERE trial_id = 1");
    assert_int_equal(nl, (size_t)points + 1);
    char *h[512];
    size_t nh = split_fields(l[0], ',', h, 512);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db,
                                        "SELECT c.point, c.pct, c.gh_rotation, c.elbow_flexion_vel, m.gh_rotation_net_nm "
                                        "FROM cycle c JOIN cycle_moment m ON m.trial_id = c.trial_id AND m.point = "
                                        "c.point AND m.model = 'lagrange' WHERE c.trial_id = 1 ORDER BY c.point",
                                        -1, &st, NULL),
                     SQLITE_OK);
    long cp = col_of(h, nh, "point"), cpct = col_of(h, nh, "pct"), cg = col_of(h, nh, "gh_rotation_deg");
    long cv = col_of(h, nh, "elbow_flexion_vel_dps"), cm = col_of(h, nh, "gh_rotation_net_nm");
    long cmer = col_of(h, nh, "mer_pct");
    assert_true(cp > 0 && cpct > 0 && cg > 0 && cv > 0 && cm > 0 && cmer > 0);
    double mer_pct = (double)q_int("SELECT round(pct * 1e6) FROM trial_event WHERE trial_id = 1 AND event = 'MER'") / 1e6;
    size_t r = 1;
    while (sqlite3_step(st) == SQLITE_ROW) {
        char *f[512];
        assert_int_equal(split_fields(l[r], ',', f, 512), nh);
        assert_int_equal(atoll(f[cp]), sqlite3_column_int64(st, 0));
        near(num(f[cpct]), sqlite3_column_double(st, 1), 1e-9, "pct", r);
        near(num(f[cg]), sqlite3_column_double(st, 2) * RAD2DEG, 1e-8, "gh_rotation_deg", r);
        near(num(f[cv]), sqlite3_column_double(st, 3) * RAD2DEG, 1e-8, "elbow_flexion_vel_dps", r);
        near(num(f[cm]), sqlite3_column_double(st, 4), 1e-8, "gh_rotation_net_nm", r);
        near(num(f[cmer]), mer_pct, 1e-6, "mer_pct", r);
        r++;
    }
    sqlite3_finalize(st);
    assert_int_equal(r, nl);
    free(l);
    free(t.buf);
}

/* --cycle carries every column of cycle_load for the model (N, N m, unconverted) and the
 * field's five names under their MODEL.md 4b definitions, read back against the view. */
static void test_cycle_loads(void **state)
{
    (void)state;
    long long id = 1;
    export_options o = {.trials = &id, .n_trials = 1, .cycle = 1, .msg = quiet()};
    text t = {0};
    FILE *m = open_text(&t);
    pl_err err;
    assert_int_equal(export_csv(db, &o, m, &err), PL_OK);
    fclose(m);
    char **l;
    size_t nl = split_lines(t.buf, &l);
    char *h[512];
    size_t nh = split_fields(l[0], ',', h, 512);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT * FROM cycle_load WHERE trial_id = 1 AND model = 'lagrange' ORDER BY point",
                                        -1, &st, NULL),
                     SQLITE_OK);
    int nc = sqlite3_column_count(st);
    long col[64];
    int n_load = 0;
    for (int c = 0; c < nc && c < 64; c++) {
        const char *name = sqlite3_column_name(st, c);
        col[c] = -1;
        if (!strcmp(name, "trial_id") || !strcmp(name, "model") || !strcmp(name, "point") || !strcmp(name, "pct"))
            continue;
        col[c] = col_of(h, nh, name);
        assert_true(col[c] > 0);
        n_load++;
    }
    assert_int_equal(n_load, 36);
    /* the field's names: (export column, cycle_load column) */
    static const char *const field[5][2] = {{"elbow_varus_moment_nm", "elbow_moment_x_nm"},
                                            {"elbow_compressive_force_n", "elbow_force_z_n"},
                                            {"shoulder_compressive_force_n", "shoulder_force_z_n"},
                                            {"shoulder_anterior_force_n", "shoulder_force_x_n"},
                                            {"shoulder_internal_rotation_moment_nm", "shoulder_moment_z_nm"}};
    long fcol[5], fsrc[5];
    for (int k = 0; k < 5; k++) {
        fcol[k] = col_of(h, nh, field[k][0]);
        assert_true(fcol[k] > 0);
        fsrc[k] = -1;
        for (int c = 0; c < nc; c++)
            if (!strcmp(sqlite3_column_name(st, c), field[k][1]))
                fsrc[k] = c;
        assert_true(fsrc[k] >= 0);
    }
    size_t r = 1, finite = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        char *f[512];
        assert_true(r < nl);
        assert_int_equal(split_fields(l[r], ',', f, 512), nh);
        for (int c = 0; c < nc && c < 64; c++) {
            if (col[c] < 0)
                continue;
            if (sqlite3_column_type(st, c) == SQLITE_NULL) {
                assert_string_equal(f[col[c]], "");
                continue;
            }
            double want = sqlite3_column_double(st, c);
            near(num(f[col[c]]), want, 1e-9 * fmax(1.0, fabs(want)), sqlite3_column_name(st, c), r);
            finite++;
        }
        for (int k = 0; k < 5; k++) {
            double want = sqlite3_column_double(st, (int)fsrc[k]);
            near(num(f[fcol[k]]), want, 1e-9 * fmax(1.0, fabs(want)), field[k][0], r);
        }
        r++;
    }
    sqlite3_finalize(st);
    assert_int_equal(r, nl);
    assert_true(finite > 36 * 90);
    /* the varus moment is positive somewhere in late cocking, as MODEL.md 4b's sign says */
    assert_true(q_int("SELECT max(elbow_moment_x_nm) > 0 FROM cycle_load WHERE trial_id = 1 AND model = 'lagrange'") == 1);
    free(l);
    free(t.buf);
}

/* ---- OpenSim files ---------------------------------------------------------------------- */

static void test_trc(void **state)
{
    (void)state;
    text t = {0};
    FILE *m = open_text(&t);
    pl_err err;
    assert_int_equal(export_trc(db, 2, "p.trc", m, &err), PL_OK);
    fclose(m);
    char **l;
    size_t nl = split_lines(t.buf, &l);
    char *f[1024];
    size_t n = split_fields(l[0], '\t', f, 1024);
    assert_int_equal(n, 4);
    assert_string_equal(f[3], "p.trc");
    n = split_fields(l[2], '\t', f, 1024);
    long long frames = q_int("SELECT frames FROM trial WHERE id = 2");
    long long nmk = q_int("SELECT count(*) FROM marker WHERE trial_id = 2 AND point_kind = 'marker'");
    assert_int_equal(atoll(f[2]), frames);
    assert_int_equal(atoll(f[3]), nmk);
    assert_string_equal(f[4], "mm");
    assert_int_equal(nl, 6 + (size_t)frames);
    char *labels[1024];
    size_t nlab = split_fields(l[3], '\t', labels, 1024);
    assert_int_equal(nlab, 2 + 3 * (size_t)nmk);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT bare_label, samples FROM marker WHERE trial_id = 2 AND point_kind "
                                            "= 'marker' ORDER BY idx",
                                        -1, &st, NULL),
                     SQLITE_OK);
    char **rows = malloc((size_t)frames * sizeof *rows);
    char ***cells = malloc((size_t)frames * sizeof *cells);
    for (long long i = 0; i < frames; i++) {
        cells[i] = malloc(1024 * sizeof(char *));
        rows[i] = l[6 + i];
        assert_int_equal(split_fields(rows[i], '\t', cells[i], 1024), 2 + 3 * (size_t)nmk);
    }
    size_t mk = 0, missing = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        assert_string_equal(labels[2 + 3 * mk], (const char *)sqlite3_column_text(st, 0));
        float *b = malloc(((size_t)frames ? (size_t)frames : 1) * 4 * sizeof *b);
        assert_non_null(b);
        assert_int_equal(blob_decode_f32(sqlite3_column_blob(st, 1), (size_t)sqlite3_column_bytes(st, 1),
                                         (size_t)frames * 4, b),
                         BLOB_OK);
        for (long long i = 0; i < frames; i++) {
            const float *s = b + 4 * i;
            for (int a = 0; a < 3; a++) {
                const char *c = cells[i][2 + 3 * mk + (size_t)a];
                if (s[3] < 0) {
                    assert_string_equal(c, "");
                    missing += a == 0;
                } else {
                    near(strtod(c, NULL), 1000.0 * (double)s[a], 1e-12, "trc", (size_t)i);
                }
            }
        }
        free(b);
        mk++;
    }
    sqlite3_finalize(st);
    assert_int_equal(mk, (size_t)nmk);
    for (long long i = 0; i < frames; i++)
        free(cells[i]);
    free(cells);
    free(rows);
    free(l);
    free(t.buf);
    (void)missing;
}

static void test_mot_sto(void **state)
{
    (void)state;
    text t = {0};
    FILE *m = open_text(&t);
    pl_err err;
    assert_int_equal(export_mot(db, 1, m, &err), PL_OK);
    fclose(m);
    char **l;
    size_t nl = split_lines(t.buf, &l);
    size_t nq;
    double *q = blob64("SELECT q FROM trial_kinematics WHERE trial_id = 1", &nq);
    size_t nf = nq / 13;
    assert_string_equal(l[0], "Coordinates");
    assert_string_equal(l[4], "inDegrees=yes");
    size_t hdr = 0;
    while (strcmp(l[hdr], "endheader"))
        hdr++;
    char *h[64];
    size_t nh = split_fields(l[hdr + 1], '\t', h, 64);
    assert_int_equal(nh, 14);
    assert_string_equal(h[1], "trunk_tx");
    assert_string_equal(h[13], "wrist_pronation");
    assert_int_equal(nl, hdr + 2 + nf);
    for (size_t i = 0; i < nf; i++) {
        char *f[64];
        assert_int_equal(split_fields(l[hdr + 2 + i], '\t', f, 64), 14);
        for (size_t c = 0; c < 13; c++) {
            double want = q[i * 13 + c] * (c >= 3 ? RAD2DEG : 1.0);
            near(strcmp(f[1 + c], "NaN") ? strtod(f[1 + c], NULL) : NAN, want, 1e-8, h[1 + c], i);
        }
    }
    free(q);
    free(l);
    free(t.buf);

    t = (text){0};
    m = open_text(&t);
    assert_int_equal(export_sto(db, 1, NULL, m, &err), PL_OK);
    fclose(m);
    nl = split_lines(t.buf, &l);
    assert_string_equal(l[0], "Inverse Dynamics Generalized Forces");
    assert_string_equal(l[4], "inDegrees=no");
    hdr = 0;
    while (strcmp(l[hdr], "endheader"))
        hdr++;
    nh = split_fields(l[hdr + 1], '\t', h, 64);
    assert_int_equal(nh, 14);
    assert_string_equal(h[1], "trunk_tx_force");
    assert_string_equal(h[9], "gh_rotation_moment");
    size_t nn;
    double *net = blob64("SELECT net FROM trial_dynamics WHERE trial_id = 1 AND model = 'lagrange'", &nn);
    assert_int_equal(nn, nf * 13);
    for (size_t i = 0; i < nf; i++) {
        char *f[64];
        assert_int_equal(split_fields(l[hdr + 2 + i], '\t', f, 64), 14);
        for (size_t c = 0; c < 13; c++)
            near(strcmp(f[1 + c], "NaN") ? strtod(f[1 + c], NULL) : NAN, net[i * 13 + c], 1e-12, h[1 + c], i);
    }
    free(net);
    free(l);
    free(t.buf);
    m = fopen("/dev/null", "w");
    assert_int_equal(export_sto(db, 1, "newton", m, &err), PL_ENOTFOUND);
    assert_int_equal(export_mot(db, 99, m, &err), PL_ENOTFOUND);
    fclose(m);
}

static void test_view(void **state)
{
    (void)state;
    long long *ids;
    size_t n;
    pl_err err;
    assert_int_equal(export_view_trials(db, "pitch_trial", &ids, &n, &err), PL_OK);
    assert_int_equal(n, (size_t)q_int("SELECT count(DISTINCT trial_id) FROM pitch_trial"));
    for (size_t k = 1; k < n; k++)
        assert_true(ids[k] > ids[k - 1]);
    free(ids);
    assert_int_equal(export_view_trials(db, "no_view", &ids, &n, &err), PL_ENOTFOUND);
    assert_int_equal(export_view_trials(db, "pitch_trial; DROP TABLE trial", &ids, &n, &err), PL_EUSAGE);
    assert_int_equal(export_view_trials(db, "model_param", &ids, &n, &err), PL_EDATA);
}

/* ---- events back into the C3D ------------------------------------------------------------- */

static unsigned le16(const unsigned char *p) { return (unsigned)p[0] | (unsigned)p[1] << 8; }

/* GROUP:NAME's data in an Intel C3D file, walked by hand. */
static const unsigned char *find_param(const unsigned char *file, size_t size, const char *group, const char *name,
                                       const unsigned char **dims, int *nd)
{
    const unsigned char *p = file + (size_t)(file[0] - 1) * 512 + 4, *end = file + size;
    int gid = 0;
    for (int pass = 0; pass < 2; pass++)
        for (const unsigned char *q = p; q + 4 < end;) {
            int nl = abs((signed char)q[0]), id = (signed char)q[1];
            if (!nl)
                break;
            unsigned next = le16(q + 2 + nl);
            if (pass == 0 && id < 0 && (size_t)nl == strlen(group) && !memcmp(q + 2, group, (size_t)nl))
                gid = -id;
            if (pass == 1 && gid && id == gid && (size_t)nl == strlen(name) && !memcmp(q + 2, name, (size_t)nl)) {
                *nd = q[2 + nl + 3];
                *dims = q + 2 + nl + 4;
                return *dims + *nd;
            }
            if (!next)
                break;
            q += 2 + nl + next;
        }
    return NULL;
}

static void test_write_events(void **state)
{
    (void)state;
    char out[512];
    snprintf(out, sizeof out, "%s/events.c3d", tmpdir);
    size_t n;
    pl_err err;
    assert_int_equal(ingest_c3d_events_write(db, 1, out, &n, &err), PL_OK);
    assert_int_equal(n, 4);
    FILE *fp = fopen(out, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    size_t size = (size_t)ftell(fp);
    fseek(fp, 0, SEEK_SET);
    unsigned char *b = malloc(size);
    assert_int_equal(fread(b, 1, size, fp), size);
    fclose(fp);
    const unsigned char *dims;
    int nd;
    const unsigned char *d = find_param(b, size, "EVENT", "USED", &dims, &nd);
    assert_non_null(d);
    unsigned used = le16(d);
    const unsigned char *lab = find_param(b, size, "EVENT", "LABELS", &dims, &nd);
    unsigned lw = dims[0];
    const unsigned char *ctx = find_param(b, size, "EVENT", "CONTEXTS", &dims, &nd);
    unsigned cw = dims[0];
    const unsigned char *tim = find_param(b, size, "EVENT", "TIMES", &dims, &nd);
    assert_non_null(lab);
    assert_non_null(ctx);
    assert_non_null(tim);
    double rate = (double)q_int("SELECT point_rate FROM trial WHERE id = 1");
    long long first = q_int("SELECT first_frame FROM trial WHERE id = 1");
    int left = (int)q_int("SELECT p.throws = 'L' FROM trial t JOIN session s ON s.id = t.session_id JOIN pitcher p ON "
                          "p.id = s.pitcher_id WHERE t.id = 1");
    static const char *const ev[4] = {"FC", "MER", "BR", "MIR"};
    static const char *const want[4] = {"Foot Strike", "MER", "Ball Release", "MIR"};
    int found = 0;
    for (unsigned k = 0; k < used; k++) {
        char l[64], c[64];
        snprintf(l, sizeof l, "%.*s", (int)lw, (const char *)lab + k * lw);
        snprintf(c, sizeof c, "%.*s", (int)cw, (const char *)ctx + k * cw);
        for (char *e = l + strlen(l); e > l && e[-1] == ' '; e--)
            e[-1] = 0;
        for (char *e = c + strlen(c); e > c && e[-1] == ' '; e--)
            e[-1] = 0;
        float mins = f32(tim + 8 * k), secs = f32(tim + 8 * k + 4);
        for (int e = 0; e < 4; e++) {
            if (strcmp(l, want[e]))
                continue;
            char sql[200];
            snprintf(sql, sizeof sql, "SELECT frame FROM trial_event WHERE trial_id = 1 AND event = '%s'", ev[e]);
            long long fr = q_int(sql);
            near(60.0 * mins + secs, (double)(first + fr - 1) / rate, 1e-6, want[e], k);
            assert_string_equal(c, e == 0 ? (left ? "Right" : "Left") : "General");
            found++;
        }
    }
    assert_int_equal(found, 4);
    free(b);
    /* Every point sample and analog value of the copy equals the original's. */
    char orig[1024];
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT path FROM trial WHERE id = 1", -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    snprintf(orig, sizeof orig, "%s", (const char *)sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    c3d_file *a, *c;
    c3d_error ce;
    assert_int_equal(c3d_open_path(orig, NULL, &a, &ce), C3D_OK);
    assert_int_equal(c3d_open_path(out, NULL, &c, &ce), C3D_OK);
    const c3d_info *ia = c3d_get_info(a), *ic = c3d_get_info(c);
    assert_int_equal(ia->n_points, ic->n_points);
    assert_int_equal(ia->n_frames, ic->n_frames);
    assert_int_equal(ia->n_analog, ic->n_analog);
    const float *xa = c3d_point_xyz(a), *xc = c3d_point_xyz(c);
    const uint8_t *fa = c3d_point_flags(a), *fc = c3d_point_flags(c);
    for (size_t s = 0; s < ia->n_points * ia->n_frames; s++) {
        assert_int_equal(fa[s] & C3D_SAMPLE_VALID, fc[s] & C3D_SAMPLE_VALID);
        if (fa[s] & C3D_SAMPLE_VALID)
            for (int k = 0; k < 3; k++)
                assert_true(xa[3 * s + (size_t)k] == xc[3 * s + (size_t)k]);
    }
    const float *aa = c3d_analog_scaled(a), *ac = c3d_analog_scaled(c);
    for (size_t k = 0; k < c3d_analog_sample_count(a) * ia->n_analog; k++)
        near(ac[k], aa[k], 1e-6, "analog", k);
    for (size_t p = 0; p < ia->n_points; p++)
        assert_string_equal(c3d_points(a)[p].label, c3d_points(c)[p].label);
    c3d_close(a);
    c3d_close(c);
    /* A second run over the copy replaces its own events instead of adding more. */
    char out2[512], sql[1200];
    snprintf(out2, sizeof out2, "%s/events2.c3d", tmpdir);
    snprintf(sql, sizeof sql, "UPDATE trial SET path = '%s' WHERE id = 1", out);
    assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(ingest_c3d_events_write(db, 1, out2, &n, &err), PL_OK);
    snprintf(sql, sizeof sql, "UPDATE trial SET path = '%s' WHERE id = 1", orig);
    assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(c3d_open_path(out2, NULL, &c, &ce), C3D_OK);
    size_t nev, group = 0;
    const c3d_event *evs = c3d_events(c, &nev);
    for (size_t k = 0; k < nev; k++)
        group += evs[k].source == C3D_EVENT_GROUP;
    assert_int_equal(group, 4);
    c3d_close(c);
    assert_int_equal(ingest_c3d_events_write(db, 99, out2, &n, &err), PL_ENOTFOUND);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_long_csv), cmocka_unit_test(test_cycle_csv), cmocka_unit_test(test_cycle_loads), cmocka_unit_test(test_trc),
        cmocka_unit_test(test_mot_sto),  cmocka_unit_test(test_view),      cmocka_unit_test(test_write_events),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
