/* test_storage.c - the stored series through SQLite (schema/015_storage.sql,
 * schema/018_storage.sql, src/base/blob_sql.c): a database written before migration 015 (raw
 * float64 BLOBs, one cycle row per point) still reads after it (the BLOBs exactly, the cycle
 * rows packed into series, so on the derived series' grid), the cycle views spell out the
 * per-trial series point by point, Newton-Euler rows stored relative to the Lagrangian ones
 * read through the views and survive the deletion of their reference, pitchlab_series()
 * reads any layout, and the table-valued pitchlab_points() the views read gives exactly
 * pitchlab_series()'s values, row for row.  Expected values are the inputs put on the grid blob.h defines, computed
 * here. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/blob.h"
#include "base/db.h"
#include "base/embedded_sql.h"
#include "base/err.h"
#include "testutil.h"

static char tmpdir[256];

/* x on the grid of a column whose largest magnitude is m (blob.h): the nearest multiple of
 * 2^(floor(log2 m) - 16). */
static double on_grid(double m, double x)
{
    double step = m > 0 ? pow(2.0, floor(log2(m)) - 16) : 1;
    return nearbyint(x / step) * step;
}

static double column_max(const double *v, size_t rows, size_t cols, size_t c)
{
    double m = 0;
    for (size_t r = 0; r < rows; r++)
        if (isfinite(v[r * cols + c]))
            m = fmax(m, fabs(v[r * cols + c]));
    return m;
}

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_storage");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static void exec(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK)
        fail_msg("%s: %s", sql, msg ? msg : "?");
}

static double q_real(sqlite3 *db, const char *sql, int *is_null)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    *is_null = sqlite3_column_type(st, 0) == SQLITE_NULL;
    double v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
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

/* The schema as it was before migration 015: every earlier migration, applied by hand. */
static void make_legacy(const char *path)
{
    sqlite3 *db;
    assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
    exec(db, "PRAGMA application_id = 1347174722"); /* 0x504C4142, db.h */
    int last = 0;
    for (int v = 1; v < 15; v++)
        for (size_t i = 0; i < embedded_sql_count; i++) {
            const char *name = embedded_sql_files[i].name;
            if (strncmp(name, "schema/", 7) == 0 && atoi(name + 7) == v) {
                exec(db, embedded_sql_files[i].text);
                last = v;
            }
        }
    char pragma[64];
    snprintf(pragma, sizeof pragma, "PRAGMA user_version = %d", last);
    exec(db, pragma);
    exec(db, "INSERT INTO trial (id, path, content_hash, bytes, frames, n_markers, n_analog, imported_at, "
             "pitchlab_version) VALUES (1, '/a.c3d', 'h', 1, 3, 0, 0, 'now', 'v'), "
             "(2, '/b.c3d', 'h2', 1, 3, 0, 0, 'now', 'v')");
    /* q as the little-endian float64 pitchlab wrote before: 3 frames x 13. */
    unsigned char q[3 * 13 * 8];
    for (int k = 0; k < 3 * 13; k++) {
        double d = 0.1 * k + 1e-12; /* not a float32 */
        uint64_t u;
        memcpy(&u, &d, 8);
        for (int b = 0; b < 8; b++)
            q[8 * k + b] = (unsigned char)(u >> (8 * b));
    }
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db,
                                        "INSERT INTO trial_kinematics (trial_id, status, frames, filter_cutoff_hz, "
                                        "filter_order, max_gap, deriv_method, cycle_registration, q, input_hash, "
                                        "param_hash, pitchlab_version, computed_at) VALUES (1, 'ok', 3, 13, 4, 10, "
                                        "'central', 'linear', ?1, 'i', 'p', 'v', 'now')",
                                        -1, &st, NULL),
                     SQLITE_OK);
    sqlite3_bind_blob(st, 1, q, sizeof q, SQLITE_STATIC);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    exec(db, "INSERT INTO cycle (trial_id, point, pct, trunk_tilt, wrist_pronation_vel) VALUES "
             "(1, 0, 0, 0.123456789012345, NULL), (1, 1, 100, -2.5, 7.000000000001)");
    exec(db, "INSERT INTO cycle_moment (trial_id, model, point, pct, gh_rotation_net_nm) VALUES "
             "(1, 'newton', 0, 0, 41.0000000001)");
    exec(db, "INSERT INTO cycle_load (trial_id, model, point, pct, wrist_prox_moment_z_nm) VALUES "
             "(1, 'lagrange', 3, 100, -3.25)"); /* points 0-2 never written: missing */
    sqlite3_close(db);
}

static void test_legacy_database_reads(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/legacy.db", tmpdir);
    make_legacy(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    assert_int_equal(q_int(db, "PRAGMA user_version"), db_schema_version());
    int null;
    /* The old float64 BLOB, value by value and exactly. */
    assert_int_equal(q_int(db, "SELECT pitchlab_series(q) FROM trial_kinematics"), 39);
    assert_true(q_real(db, "SELECT pitchlab_series(q, 38) FROM trial_kinematics", &null) == 0.1 * 38 + 1e-12);
    assert_false(null);
    q_real(db, "SELECT pitchlab_series(q, 39) FROM trial_kinematics", &null);
    assert_true(null);
    q_real(db, "SELECT pitchlab_series(q, -1) FROM trial_kinematics", &null);
    assert_true(null);
    q_real(db, "SELECT pitchlab_series(NULL, 0)", &null);
    assert_true(null);
    q_real(db, "SELECT pitchlab_series(x'0102', 0)", &null);
    assert_true(null);
    /* The old cycle rows, packed into series, through the views: what they held on the grid. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_series"), 1);
    assert_true(q_real(db, "SELECT trunk_tilt FROM cycle WHERE trial_id = 1 AND point = 0", &null) ==
                on_grid(2.5, 0.123456789012345)); /* the column also holds -2.5 */
    assert_true(q_real(db, "SELECT wrist_pronation_vel FROM cycle WHERE point = 1", &null) ==
                on_grid(7.000000000001, 7.000000000001));
    assert_true(q_real(db, "SELECT pct FROM cycle WHERE point = 1", &null) == 100);
    q_real(db, "SELECT wrist_pronation_vel FROM cycle WHERE point = 0", &null);
    assert_true(null);
    q_real(db, "SELECT trunk_lean FROM cycle WHERE point = 0", &null); /* never written */
    assert_true(null);
    assert_true(q_real(db, "SELECT gh_rotation_net_nm FROM cycle_moment WHERE model = 'newton'", &null) ==
                on_grid(41.0000000001, 41.0000000001));
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_load"), 4);
    assert_true(q_real(db, "SELECT pct FROM cycle_load WHERE point = 3", &null) == 100);
    assert_true(q_real(db, "SELECT wrist_prox_moment_z_nm FROM cycle_load WHERE point = 3", &null) == -3.25);
    q_real(db, "SELECT wrist_prox_moment_z_nm FROM cycle_load WHERE point = 1", &null);
    assert_true(null);
    assert_int_equal(q_int(db, "SELECT count(*) FROM sqlite_schema WHERE name IN ('cycle', 'cycle_moment', "
                               "'cycle_load') AND type = 'view'"), 3);
    /* The stages delete the series (sql/queries/kin_delete.sql). */
    exec(db, "DELETE FROM cycle_series WHERE trial_id = 1");
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle"), 0);
    db_close(db);
}

static void test_cycle_series_views(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/new.db", tmpdir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    exec(db, "INSERT INTO trial (id, path, content_hash, bytes, frames, n_markers, n_analog, imported_at, "
             "pitchlab_version) VALUES (7, '/c.c3d', 'h', 1, 3, 0, 0, 'now', 'v')");
    /* 150 points (beyond the 101 the migration provides: cycle_point grows) x 20 columns. */
    const size_t np = 150, nc = 20;
    double *v = malloc(np * nc * sizeof *v);
    assert_non_null(v);
    for (size_t p = 0; p < np; p++)
        for (size_t c = 0; c < nc; c++)
            v[p * nc + c] = sin(0.05 * (double)p + (double)c) * (double)(c + 1) + 1e-9;
    v[17 * nc + 3] = NAN; /* gh_abduction at point 17 */
    assert_int_equal(db_cycle_points(db, np, &err), PL_OK);
    assert_int_equal(db_cycle_points(db, 20, &err), PL_OK); /* never shrinks */
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle_point"), (long long)np);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO cycle_series (trial_id, points, data) VALUES (7, ?1, ?2)", -1,
                                        &st, NULL),
                     SQLITE_OK);
    sqlite3_bind_int64(st, 1, (sqlite3_int64)np);
    assert_int_equal(db_bind_series(st, 2, v, np * nc, nc), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle WHERE trial_id = 7"), (long long)np);
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT point, pct, trunk_tilt, gh_abduction, wrist_pronation_vel "
                                            "FROM cycle WHERE trial_id = 7 ORDER BY point",
                                        -1, &st, NULL),
                     SQLITE_OK);
    size_t p = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        assert_int_equal(sqlite3_column_int64(st, 0), (long long)p);
        assert_true(sqlite3_column_double(st, 1) == 100.0 * (double)p / (double)(np - 1));
        assert_true(sqlite3_column_double(st, 2) == on_grid(column_max(v, np, nc, 0), v[p * nc]));
        if (p == 17)
            assert_int_equal(sqlite3_column_type(st, 3), SQLITE_NULL);
        else
            assert_true(sqlite3_column_double(st, 3) == on_grid(column_max(v, np, nc, 3), v[p * nc + 3]));
        assert_true(sqlite3_column_double(st, 4) == on_grid(column_max(v, np, nc, 19), v[p * nc + 19]));
        p++;
    }
    sqlite3_finalize(st);
    assert_int_equal(p, np);
    /* A peak over the cycle, as the summary views take it. */
    int null;
    double mx = -INFINITY;
    for (size_t k = 0; k < np; k++)
        mx = fmax(mx, on_grid(column_max(v, np, nc, 15), v[k * nc + 15])); /* gh_rotation_vel */
    assert_true(q_real(db, "SELECT max(gh_rotation_vel) FROM cycle WHERE trial_id = 7", &null) == mx);
    /* pitchlab_pack refuses rows of another width and negative rows. */
    assert_int_not_equal(sqlite3_exec(db, "SELECT pitchlab_pack(2, 0, 1.0)", NULL, NULL, NULL), SQLITE_OK);
    assert_int_not_equal(sqlite3_exec(db, "SELECT pitchlab_pack(1, -1, 1.0)", NULL, NULL, NULL), SQLITE_OK);
    assert_true(q_real(db, "SELECT pitchlab_series(pitchlab_pack(1, 1, 2.5), 1)", &null) == 2.5);
    q_real(db, "SELECT pitchlab_series(pitchlab_pack(1, 1, 2.5), 0)", &null);
    assert_true(null);
    /* Deleting the trial deletes its series. */
    exec(db, "DELETE FROM trial WHERE id = 7");
    assert_int_equal(q_int(db, "SELECT count(*) FROM cycle"), 0);
    free(v);
    db_close(db);
}

/* A Newton-Euler cycle_moment series stored relative to the Lagrangian one reads through the
 * view on the Lagrangian grid, reads as NULL without its reference, and keeps its values when
 * the Lagrangian row is changed or deleted (the triggers of migration 018 resolve it first). */
static void test_relative_rows(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/rel.db", tmpdir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    exec(db, "INSERT INTO trial (id, path, content_hash, bytes, frames, n_markers, n_analog, imported_at, "
             "pitchlab_version) VALUES (3, '/r.c3d', 'h', 1, 3, 0, 0, 'now', 'v')");
    const size_t np = 101, nc = 28;
    double *lag = malloc(np * nc * sizeof *lag), *newt = malloc(np * nc * sizeof *newt);
    assert_non_null(lag);
    assert_non_null(newt);
    for (size_t p = 0; p < np; p++)
        for (size_t c = 0; c < nc; c++) {
            lag[p * nc + c] = 40 * sin(0.07 * (double)p + (double)c) + (double)c;
            newt[p * nc + c] = lag[p * nc + c] * (1 + 1e-10) + (p < 70 && c % 7 == 0 ? 0.3 * sin(0.1 * (double)p) : 0);
        }
    assert_int_equal(db_cycle_points(db, np, &err), PL_OK);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO cycle_moment_series (trial_id, model, points, data) "
                                            "VALUES (3, ?1, ?2, ?3)", -1, &st, NULL),
                     SQLITE_OK);
    sqlite3_bind_text(st, 1, "lagrange", -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)np);
    assert_int_equal(db_bind_series(st, 3, lag, np * nc, nc), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_reset(st);
    sqlite3_stmt *ref;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT data FROM cycle_moment_series WHERE model = 'lagrange'", -1, &ref,
                                        NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(ref), SQLITE_ROW);
    sqlite3_bind_text(st, 1, "newton", -1, SQLITE_STATIC);
    assert_int_equal(db_bind_series_ref(st, 3, newt, np * nc, nc, sqlite3_column_blob(ref, 0),
                                        (size_t)sqlite3_column_bytes(ref, 0)),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(ref);
    sqlite3_finalize(st);
    /* Stored relative, and smaller than the reference. */
    assert_int_equal(q_int(db, "SELECT hex(substr(data, 6, 1)) = '06' FROM cycle_moment_series WHERE model = 'newton'"),
                     1);
    assert_int_equal(q_int(db, "SELECT (SELECT length(data) FROM cycle_moment_series WHERE model = 'newton') * 2 < "
                               "(SELECT length(data) FROM cycle_moment_series WHERE model = 'lagrange')"),
                     1);
    int null;
    q_real(db, "SELECT pitchlab_series(data, 0) FROM cycle_moment_series WHERE model = 'newton'", &null);
    assert_true(null); /* no reference given: NULL, not a wrong number */
    const char *check = "SELECT point, gh_abduction_net_nm, elbow_flexion_infraspinatus_nm FROM cycle_moment "
                        "WHERE model = 'newton' ORDER BY point";
    for (int round = 0; round < 3; round++) {
        if (round == 1)
            exec(db, "UPDATE cycle_moment_series SET data = x'00' WHERE model = 'lagrange'");
        if (round == 2)
            exec(db, "DELETE FROM cycle_moment_series WHERE model = 'lagrange'");
        assert_int_equal(sqlite3_prepare_v2(db, check, -1, &st, NULL), SQLITE_OK);
        size_t p = 0;
        while (sqlite3_step(st) == SQLITE_ROW) {
            assert_int_equal(sqlite3_column_int64(st, 0), (long long)p);
            /* On the Lagrangian grid, also after the reference is gone. */
            assert_true(sqlite3_column_double(st, 1) == on_grid(column_max(lag, np, nc, 0), newt[p * nc]));
            assert_true(sqlite3_column_double(st, 2) == on_grid(column_max(lag, np, nc, 27), newt[p * nc + 27]));
            p++;
        }
        sqlite3_finalize(st);
        assert_int_equal(p, np);
        assert_int_equal(q_int(db, "SELECT hex(substr(data, 6, 1)) = '06' FROM cycle_moment_series WHERE model = 'newton'"),
                         round == 0);
    }
    free(lag);
    free(newt);
    db_close(db);
}

/* pitchlab_points(data, columns, points [, ref]) against pitchlab_series, value by value: a
 * plain and a relative series (with and without its reference), a series shorter than
 * points x columns, a NULL and a malformed BLOB (rows of NULLs), two series read at once,
 * and a column count out of range (an error). */
static void test_points_function(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/points.db", tmpdir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    exec(db, "INSERT INTO trial (id, path, content_hash, bytes, frames, n_markers, n_analog, imported_at, "
             "pitchlab_version) VALUES (4, '/p.c3d', 'h', 1, 3, 0, 0, 'now', 'v')");
    const size_t np = 31, nc = 5;
    double lag[31 * 5], newt[31 * 5];
    for (size_t k = 0; k < np * nc; k++) {
        lag[k] = 12 * cos(0.3 * (double)k) - 0.5 * (double)(k % nc);
        newt[k] = lag[k] * (1 + 1e-9) + (k % 3 == 0 ? 0.01 : 0);
    }
    lag[7] = NAN;       /* missing in the reference only */
    newt[40] = INFINITY; /* missing in the relative series only */
    exec(db, "CREATE TEMP TABLE s (id INTEGER PRIMARY KEY, points INTEGER, data BLOB, ref BLOB)");
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO s (id, points, data) VALUES (?1, ?2, ?3)", -1, &st, NULL),
                     SQLITE_OK);
    sqlite3_bind_int(st, 1, 1);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)np);
    assert_int_equal(db_bind_series(st, 3, lag, np * nc, nc), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_reset(st);
    sqlite3_stmt *rd;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT data FROM s WHERE id = 1", -1, &rd, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(rd), SQLITE_ROW);
    sqlite3_bind_int(st, 1, 2);
    assert_int_equal(db_bind_series_ref(st, 3, newt, np * nc, nc, sqlite3_column_blob(rd, 0),
                                        (size_t)sqlite3_column_bytes(rd, 0)),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(rd);
    sqlite3_finalize(st);
    exec(db, "UPDATE s SET ref = (SELECT data FROM s WHERE id = 1) WHERE id = 2");
    assert_int_equal(q_int(db, "SELECT hex(substr(data, 6, 1)) = '06' FROM s WHERE id = 2"), 1); /* relative */
    /* 3: the relative series without its reference; 4: more points than it holds; 5: NULL;
     * 6: not a series. */
    exec(db, "INSERT INTO s (id, points, data, ref) SELECT 3, points, data, NULL FROM s WHERE id = 2");
    exec(db, "INSERT INTO s (id, points, data, ref) SELECT 4, points + 4, data, NULL FROM s WHERE id = 1");
    exec(db, "INSERT INTO s (id, points, data, ref) VALUES (5, 3, NULL, NULL), (6, 2, x'0102', NULL)");
    /* Every value of every series, through both functions. */
    long long rows = 0, same = 0, nulls = 0;
    assert_int_equal(sqlite3_prepare_v2(db,
                                        "SELECT s.id, p.point, p.v0, p.v1, p.v2, p.v3, p.v4, p.v5, "
                                        "pitchlab_series(s.data, p.point * 5 + 0, s.ref), "
                                        "pitchlab_series(s.data, p.point * 5 + 1, s.ref), "
                                        "pitchlab_series(s.data, p.point * 5 + 2, s.ref), "
                                        "pitchlab_series(s.data, p.point * 5 + 3, s.ref), "
                                        "pitchlab_series(s.data, p.point * 5 + 4, s.ref) "
                                        "FROM s CROSS JOIN pitchlab_points(s.data, 5, s.points, s.ref) p ORDER BY s.id",
                                        -1, &st, NULL),
                     SQLITE_OK);
    long long expect_point = 0, last_id = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(st, 0);
        if (id != last_id)
            expect_point = 0;
        last_id = id;
        assert_int_equal(sqlite3_column_int64(st, 1), expect_point++); /* in point order */
        for (int c = 0; c < 5; c++) {
            int ta = sqlite3_column_type(st, 2 + c), tb = sqlite3_column_type(st, 8 + c);
            assert_int_equal(ta, tb);
            if (ta == SQLITE_NULL)
                nulls++;
            else
                assert_true(sqlite3_column_double(st, 2 + c) == sqlite3_column_double(st, 8 + c));
            same++;
        }
        assert_int_equal(sqlite3_column_type(st, 7), SQLITE_NULL); /* v5: past the 5 columns */
        rows++;
    }
    sqlite3_finalize(st);
    assert_int_equal(rows, 31 + 31 + 31 + 35 + 3 + 2);
    assert_int_equal(same, 5 * rows);
    /* NULLs: lag[7] and newt[40], series 3 (no reference), 4's last 4 points, 5 and 6. */
    assert_int_equal(nulls, 1 + 1 + 31 * 5 + (1 + 4 * 5) + 3 * 5 + 2 * 5);
    int null;
    assert_true(q_real(db, "SELECT p.v2 FROM s, pitchlab_points(s.data, 5, s.points, s.ref) p WHERE s.id = 2 "
                           "AND p.point = 30", &null) == on_grid(column_max(lag, np, nc, 2), newt[30 * 5 + 2]));
    /* Two series at once (a self-join of the views reads two cursors). */
    assert_int_equal(q_int(db, "SELECT count(*) FROM s a, pitchlab_points(a.data, 5, a.points) p, s b, "
                               "pitchlab_points(b.data, 5, b.points, b.ref) q WHERE a.id = 1 AND b.id = 2 "
                               "AND q.point = p.point AND p.v1 < q.v1 + 1"),
                     31);
    assert_int_not_equal(sqlite3_exec(db, "SELECT * FROM s, pitchlab_points(s.data, 65, s.points) p", NULL, NULL, NULL),
                         SQLITE_OK);
    assert_int_not_equal(sqlite3_exec(db, "SELECT * FROM s, pitchlab_points(s.data, 0, s.points) p", NULL, NULL, NULL),
                         SQLITE_OK);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_legacy_database_reads),
        cmocka_unit_test(test_cycle_series_views),
        cmocka_unit_test(test_relative_rows),
        cmocka_unit_test(test_points_function),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
