/* test_stage.c - the stage helper (src/base/stage.h): statement table, binding by name,
 * model parameters in one read.
 *
 * Expected values come from outside the helper: statement counts from the SQL text itself,
 * parameter values from db_param_double / db_param_text (one query per name) and the
 * defaults MODEL.md gives, bound values read back with plain SQL. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/stage.h"
#include "testutil.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_stage");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static sqlite3 *open_db(const char *name)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    return db;
}

/* Statements in an SQL text counted the simple way: lines that start a DELETE. */
static size_t count_deletes(const char *text)
{
    size_t n = 0;
    for (const char *s = text; s && *s; s++)
        if ((s == text || s[-1] == '\n') && !strncmp(s, "DELETE ", 7))
            n++;
    return n;
}

enum { Q_SET_VALUE, Q_UNUSED, Q_DELETE, Q_N };

static void test_statement_table(void **state)
{
    (void)state;
    sqlite3 *db = open_db("table.db");
    const char *const names[Q_N] = {
        [Q_SET_VALUE] = "sql/queries/explore_insert_set_value.sql",
        [Q_UNUSED] = NULL,
        [Q_DELETE] = "sql/queries/dyn_delete.sql",
    };
    stage_sql *t;
    pl_err err;
    assert_int_equal(stage_sql_open(db, names, Q_N, &t, &err), PL_OK);
    assert_non_null(stage_sql_get(t, Q_SET_VALUE));
    assert_int_equal(stage_sql_count(t, Q_SET_VALUE), 1);
    assert_null(stage_sql_at(t, Q_SET_VALUE, 1));
    assert_null(stage_sql_get(t, Q_UNUSED));
    assert_int_equal(stage_sql_count(t, Q_UNUSED), 0);
    assert_null(stage_sql_get(t, Q_N));
    size_t want = count_deletes(db_query_text("sql/queries/dyn_delete.sql"));
    assert_true(want >= 5);
    assert_int_equal(stage_sql_count(t, Q_DELETE), want);
    for (size_t k = 0; k < want; k++) {
        sqlite3_stmt *st = stage_sql_at(t, Q_DELETE, k);
        assert_non_null(st);
        assert_non_null(strstr(sqlite3_sql(st), "DELETE FROM"));
    }
    assert_null(stage_sql_at(t, Q_DELETE, want));
    /* By name: the path or the base name; a prefix of a name is not the name. */
    assert_ptr_equal(stage_sql_named(t, "dyn_delete"), stage_sql_get(t, Q_DELETE));
    assert_ptr_equal(stage_sql_named(t, "sql/queries/explore_insert_set_value.sql"), stage_sql_get(t, Q_SET_VALUE));
    assert_null(stage_sql_named(t, "dyn_del"));
    assert_null(stage_sql_named(t, "dyn_trials"));
    stage_sql_close(t);
    stage_sql_close(NULL);

    sqlite3_stmt *one;
    assert_int_equal(stage_prepare(db, "sql/queries/explore_insert_set_value.sql", &one, &err), PL_OK);
    assert_non_null(strstr(sqlite3_sql(one), "muscle_param_value"));
    sqlite3_finalize(one);
    db_close(db);
}

static void test_statement_errors(void **state)
{
    (void)state;
    sqlite3 *db = open_db("errors.db");
    pl_err err;
    stage_sql *t = (stage_sql *)&err;  /* must come back NULL */
    const char *const missing[2] = {"sql/queries/dyn_delete.sql", "sql/queries/no_such_query.sql"};
    assert_int_equal(stage_sql_open(db, missing, 2, &t, &err), PL_ENOTFOUND);
    assert_null(t);
    assert_non_null(strstr(err.msg, "sql/queries/no_such_query.sql"));
    sqlite3_stmt *st = (sqlite3_stmt *)&err;
    assert_int_equal(stage_prepare(db, "sql/queries/no_such_query.sql", &st, &err), PL_ENOTFOUND);
    assert_null(st);
    /* A statement that cannot be prepared names its file; what was prepared before is
     * finalized (the sanitizer build would see a leak otherwise). */
    assert_int_equal(sqlite3_exec(db, "DROP TABLE muscle_param_value", NULL, NULL, NULL), SQLITE_OK);
    const char *const broken[2] = {"sql/queries/dyn_delete.sql", "sql/queries/explore_insert_set_value.sql"};
    assert_int_equal(stage_sql_open(db, broken, 2, &t, &err), PL_EDB);
    assert_null(t);
    assert_non_null(strstr(err.msg, "sql/queries/explore_insert_set_value.sql"));
    assert_non_null(strstr(err.msg, "muscle_param_value"));
    db_close(db);
}

static void test_bind_by_name(void **state)
{
    (void)state;
    sqlite3 *db = open_db("bind.db");
    pl_err err;
    assert_int_equal(sqlite3_exec(db, "CREATE TABLE t(i, r, x, y, z, s)", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_stmt *st;
    assert_int_equal(db_prepare(db, "INSERT INTO t VALUES (:i, :r, :x, :y, :z, :s)", &st, &err), PL_OK);
    const double series[6] = {0.5, -1.25, 2.385, 4.0, 1e-3, 7.75};
    for (int row = 0; row < 2; row++) {
        assert_int_equal(stage_bind_int(st, ":i", 9007199254740993LL + row), SQLITE_OK);
        assert_int_equal(stage_bind_real(st, ":r", row ? NAN : 2.385), SQLITE_OK);
        assert_int_equal(stage_bind_text(st, ":x", row ? "" : "biceps"), SQLITE_OK);
        assert_int_equal(stage_bind_text(st, ":y", row ? NULL : "x"), SQLITE_OK);
        assert_int_equal(stage_bind_null(st, ":z"), SQLITE_OK);
        assert_int_equal(stage_bind_series(st, ":s", series, 6, 2), SQLITE_OK);
        assert_int_equal(stage_bind_int(st, ":no_such", 1), SQLITE_RANGE);
        assert_int_equal(stage_bind_series(st, ":no_such", series, 6, 2), SQLITE_RANGE);
        long long id = 0;
        assert_int_equal(stage_step(db, st, "inserting", &id, &err), PL_OK);
        assert_int_equal(id, row + 1);
    }
    sqlite3_finalize(st);
    assert_int_equal(db_prepare(db, "SELECT i, r, x, y, z, s, typeof(r), typeof(x), typeof(y) FROM t ORDER BY rowid",
                                &st, &err), PL_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int64(st, 0), 9007199254740993LL);
    assert_true(sqlite3_column_double(st, 1) == 2.385);
    assert_string_equal((const char *)sqlite3_column_text(st, 2), "biceps");
    assert_string_equal((const char *)sqlite3_column_text(st, 3), "x");
    assert_int_equal(sqlite3_column_type(st, 4), SQLITE_NULL);
    double back[6];
    assert_int_equal(db_column_series(st, 5, 6, back), 0);
    /* Stored on the derived series' grid (base/blob.h): each of the 2 columns rounded to a
     * multiple of 2^(floor(log2 M) - 16), M its largest magnitude (2.385 and 7.75 here). */
    for (size_t k = 0; k < 6; k++) {
        double m = fmax(fmax(fabs(series[k % 2]), fabs(series[k % 2 + 2])), fabs(series[k % 2 + 4]));
        double step = pow(2.0, floor(log2(m)) - 16);
        assert_true(back[k] == nearbyint(series[k] / step) * step);
    }
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    /* The one rule: NaN, "" and NULL all bind NULL. */
    assert_string_equal((const char *)sqlite3_column_text(st, 6), "null");
    assert_string_equal((const char *)sqlite3_column_text(st, 7), "null");
    assert_string_equal((const char *)sqlite3_column_text(st, 8), "null");
    sqlite3_finalize(st);
    /* A failing step names what it was doing and leaves the statement reusable. */
    assert_int_equal(db_prepare(db, "INSERT INTO model_param(name) VALUES (:n)", &st, &err), PL_OK);
    assert_int_equal(stage_bind_text(st, ":n", "x"), SQLITE_OK);
    assert_int_equal(stage_step(db, st, "storing a parameter", NULL, &err), PL_EDB);
    assert_non_null(strstr(err.msg, "storing a parameter"));
    sqlite3_finalize(st);
    db_close(db);
}

static void test_params_match_single_reads(void **state)
{
    (void)state;
    sqlite3 *db = open_db("params.db");
    pl_err err;
    stage_params *p;
    assert_int_equal(stage_params_open(db, &p, &err), PL_OK);
    /* MODEL.md's defaults, as test_db checks them through db_param_double. */
    double v = 0;
    assert_int_equal(stage_param(p, "filter_cutoff_hz", &v, &err), PL_OK);
    assert_true(v == 15.0);
    assert_int_equal(stage_param(p, "mass_fraction_upper_arm_clauser", &v, &err), PL_OK);
    assert_true(v == 0.0263);
    char text[32];
    assert_int_equal(stage_param_text(p, "segment_table", text, sizeof text, &err), PL_OK);
    assert_string_equal(text, "clauser");
    assert_int_equal(stage_param_text(p, "segment_table", text, 4, &err), PL_OK);
    assert_string_equal(text, "cla");
    /* Every row agrees with the one-query-per-name readers of db.c. */
    sqlite3_stmt *st;
    assert_int_equal(db_prepare(db, "SELECT name, value IS NOT NULL FROM model_param", &st, &err), PL_OK);
    size_t rows = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        const char *name = (const char *)sqlite3_column_text(st, 0);
        rows++;
        if (sqlite3_column_int(st, 1)) {
            double a, b;
            assert_int_equal(db_param_double(db, name, &a, &err), PL_OK);
            assert_int_equal(stage_param(p, name, &b, &err), PL_OK);
            assert_memory_equal(&a, &b, sizeof a);
            assert_true(stage_param_has(p, name));
            assert_null(stage_param_str(p, name));
        } else {
            char a[256];
            assert_int_equal(db_param_text(db, name, a, sizeof a, &err), PL_OK);
            assert_non_null(stage_param_str(p, name));
            assert_string_equal(stage_param_str(p, name), a);
            assert_false(stage_param_has(p, name));
        }
    }
    sqlite3_finalize(st);
    assert_true(rows > 100);
    char h[33];
    assert_int_equal(db_param_set_hash(db, h, &err), PL_OK);
    assert_string_equal(stage_param_hash(p), h);
    stage_params_close(p);
    stage_params_close(NULL);
    db_close(db);
}

static void test_param_errors(void **state)
{
    (void)state;
    sqlite3 *db = open_db("param_errors.db");
    pl_err err;
    stage_params *p;
    assert_int_equal(stage_params_open(db, &p, &err), PL_OK);
    double v = 2.385;
    assert_int_equal(stage_param(p, "no_such_param", &v, &err), PL_EDATA);
    assert_string_equal(err.msg, "model parameter no_such_param is missing or not a finite number");
    assert_true(v == 2.385);
    assert_int_equal(stage_param(p, "segment_table", &v, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "segment_table"));
    char text[16];
    assert_int_equal(stage_param_text(p, "filter_cutoff_hz", text, sizeof text, &err), PL_EDATA);
    assert_string_equal(err.msg, "model parameter filter_cutoff_hz is missing or not text");
    assert_int_equal(stage_param_text(p, "zzz", text, sizeof text, &err), PL_EDATA);
    assert_null(stage_param_str(p, "zzz"));
    assert_false(stage_param_has(p, "zzz"));
    assert_false(stage_param_has(p, NULL));
    stage_params_close(p);
    /* A value that is not finite is refused by name; a change after the read is not seen. */
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET value = 1e999 WHERE name = 'filter_cutoff_hz'", NULL,
                                  NULL, NULL), SQLITE_OK);
    assert_int_equal(stage_params_open(db, &p, &err), PL_OK);
    assert_true(stage_param_has(p, "filter_cutoff_hz"));
    assert_int_equal(stage_param(p, "filter_cutoff_hz", &v, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "filter_cutoff_hz"));
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET value = 12.5 WHERE name = 'filter_cutoff_hz'", NULL,
                                  NULL, NULL), SQLITE_OK);
    assert_int_equal(stage_param(p, "filter_cutoff_hz", &v, &err), PL_EDATA);
    stage_params_close(p);
    /* A database without model_param cannot give a lookup. */
    assert_int_equal(sqlite3_exec(db, "DROP TABLE model_param", NULL, NULL, NULL), SQLITE_OK);
    p = (stage_params *)&err;
    assert_int_equal(stage_params_open(db, &p, &err), PL_EDB);
    assert_null(p);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_statement_table),
        cmocka_unit_test(test_statement_errors),
        cmocka_unit_test(test_bind_by_name),
        cmocka_unit_test(test_params_match_single_reads),
        cmocka_unit_test(test_param_errors),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
