/* test_fit_plan.c - the study plan (src/fit/fit_plan.h): header parsing and its errors, views made
 * TEMP (the database's schema unchanged), one stored fit per label however often the plan
 * runs, a step that cannot be fitted reported while the others run, --step on one label, and
 * the views a run reads evaluated once (fit_plan_materialize) with the fit of the view itself. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/db.h"
#include "fit/fit.h"
#include "fit/fit_plan.h"
#include "testutil.h"

static char dir[256];

static void test_parse(void **state)
{
    (void)state;
    fit_plan_step s[4];
    size_t n = 0;
    pl_err err;
    const char *ok = "-- title: x\n-- compare: a | v | y | pitch_type | pitcher\n-- fit: b | v | y ~ x + (1 | g)\nSELECT 1;\n";
    assert_int_equal(fit_plan_parse(ok, "ok.sql", s, 4, &n, &err), PL_OK);
    assert_int_equal(n, 2);
    assert_int_equal(s[0].compare, 1);
    assert_string_equal(s[0].label, "a");
    assert_string_equal(s[0].by, "pitch_type");
    assert_string_equal(s[1].formula, "y ~ x + (1 | g)"); /* the formula keeps its own bar */
    assert_string_equal(s[1].source, "ok.sql");
    n = 0;
    assert_int_equal(fit_plan_parse("\n\n-- compare: a | v | y\n", "bad.sql", s, 4, &n, &err), PL_EMALFORMED);
    assert_non_null(strstr(err.msg, "bad.sql:3"));
    n = 0;
    assert_int_equal(fit_plan_parse("-- fit: a |  | y ~ x\n", "e.sql", s, 4, &n, &err), PL_EMALFORMED);
    assert_non_null(strstr(err.msg, "empty"));
    n = 0;
    assert_int_equal(fit_plan_parse("-- fit: a | v | y ~ x\n-- fit: b | v | y ~ x\n", "cap.sql", s, 1, &n, &err),
                     PL_EMALFORMED);
    /* The report's own plan parses and names Table 4's steps. */
    fit_plan_step *all = calloc(FIT_PLAN_MAX_STEPS, sizeof *all);
    assert_int_equal(fit_plan_builtin(all, FIT_PLAN_MAX_STEPS, &n, &err), PL_OK);
    int t4 = 0;
    for (size_t i = 0; i < n; i++)
        t4 |= !strcmp(all[i].label, "t4_net") && all[i].compare;
    assert_true(t4);
    free(all);
}

static int count(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    int n = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return n;
}

static void test_run(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_fit_plan"), 0);
    char path[512];
    snprintf(path, sizeof path, "%s/p.db", dir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    /* 8 pitchers x 2 types x 3 pitches; y has a pitcher effect, a type effect and noise. */
    assert_int_equal(db_exec(db, "CREATE TABLE d(pitcher TEXT, pitch_type TEXT, y REAL, x REAL)", "d", &err), PL_OK);
    sqlite3_stmt *ins;
    assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO d VALUES (?1, ?2, ?3, ?4)", -1, &ins, NULL), SQLITE_OK);
    for (int p = 0; p < 8; p++)
        for (int t = 0; t < 2; t++)
            for (int k = 0; k < 3; k++) {
                char code[16];
                snprintf(code, sizeof code, "P%d", p);
                double x = 70.0 + 1.3 * p + 0.7 * k + 0.45 * t;
                double y = 50.0 + 2.385 * sin(1.7 * p) + (t ? -3.1 : 0) + 0.9 * sin(5.3 * p + 2.1 * k + t);
                sqlite3_bind_text(ins, 1, code, -1, SQLITE_TRANSIENT);
                sqlite3_bind_text(ins, 2, t ? "CB" : "FF", -1, SQLITE_STATIC);
                sqlite3_bind_double(ins, 3, y);
                sqlite3_bind_double(ins, 4, x);
                assert_int_equal(sqlite3_step(ins), SQLITE_DONE);
                sqlite3_reset(ins);
            }
    sqlite3_finalize(ins);
    int schema0 = count(db, "SELECT count(*) FROM sqlite_master");
    const char *plan = "-- compare: c1 | dv | y | pitch_type | pitcher\n"
                       "-- fit: f1 | dv | y ~ x + (1 | pitcher)\n"
                       "-- fit: bad | dv | no_such_column ~ x + (1 | pitcher)\n"
                       "DROP VIEW IF EXISTS dv;\n"
                       "CREATE VIEW dv AS SELECT * FROM d;\n";
    fit_plan_step s[8];
    size_t n = 0;
    assert_int_equal(fit_plan_parse(plan, "plan.sql", s, 8, &n, &err), PL_OK);
    assert_int_equal(fit_plan_prepare(db, plan, "plan.sql", &err), PL_OK);
    /* The view is a TEMP view: the database's own schema did not change. */
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_master"), schema0);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE name = 'dv'"), 1);
    assert_true(fit_plan_relation_exists(db, "dv"));
    FILE *devnull = fopen("/dev/null", "w");
    fit_plan_stats st;
    for (int round = 0; round < 2; round++) {
        assert_int_equal(fit_plan_run(db, s, n, NULL, devnull, &st, &err), PL_EPARTIAL);
        assert_int_equal(st.run, 2);
        assert_int_equal(st.failed, 1);
    }
    /* Run twice: still one fit per label; the failed step stored nothing. */
    assert_int_equal(count(db, "SELECT count(*) FROM fit WHERE label = 'c1'"), 1);
    assert_int_equal(count(db, "SELECT count(*) FROM fit WHERE label = 'f1'"), 1);
    assert_int_equal(count(db, "SELECT count(*) FROM fit WHERE label = 'bad'"), 0);
    assert_int_equal(count(db, "SELECT count(*) FROM fit_level_summary"), 2);
    int c1 = count(db, "SELECT id FROM fit WHERE label = 'c1'");
    assert_int_equal(fit_plan_run(db, s, n, "f1", devnull, &st, &err), PL_OK);
    assert_int_equal(st.run, 1);
    assert_int_equal(st.skipped, 2);
    assert_int_equal(count(db, "SELECT id FROM fit WHERE label = 'c1'"), c1);
    assert_int_equal(fit_plan_run(db, s, n, "nope", devnull, &st, &err), PL_ENOTFOUND);
    fclose(devnull);
    /* The snapshot tables are gone again, and dv is the plan's temp view again. */
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE type = 'table'"), 0);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE name = 'dv' AND type = 'view'"), 1);
    /* The plan's fit (read from the snapshot) is the fit of the view itself. */
    fit_options fo;
    fit_options_default(&fo);
    fo.label = "c1_direct";
    fit_result *r = NULL;
    assert_int_equal(fit_compare(db, "dv", "y", "pitch_type", "pitcher", &fo, &r, &err), PL_OK);
    fit_result_free(r);
    assert_int_equal(count(db, "SELECT count(*) FROM fit a JOIN fit b ON a.label = 'c1' AND b.label = 'c1_direct' "
                               "AND a.loglik = b.loglik AND a.data_hash = b.data_hash AND a.n_used = b.n_used"),
                     1);
    /* fit_plan_materialize: a temp view becomes a table of its rows and comes back; a table or
     * a missing name is left alone. */
    char *text = NULL;
    assert_int_equal(fit_plan_materialize(db, "dv", &text), 1);
    assert_non_null(text);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE name = 'dv' AND type = 'table'"), 1);
    assert_int_equal(count(db, "SELECT count(*) FROM dv"), 48);
    assert_int_equal(fit_plan_unmaterialize(db, "dv", text), PL_OK);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE name = 'dv' AND type = 'view'"), 1);
    assert_int_equal(fit_plan_materialize(db, "d", &text), 0);
    assert_null(text);
    assert_int_equal(fit_plan_materialize(db, "no_such_view", &text), 0);
    assert_int_equal(fit_plan_materialize(db, "dv; DROP TABLE d", &text), 0);
    assert_int_equal(count(db, "SELECT count(*) FROM d"), 48);
    /* A step over a view of the database itself runs on a second connection beside the
     * plan's own: the same fit as over the temp view of the same rows. */
    assert_int_equal(db_exec(db, "CREATE VIEW mv AS SELECT * FROM d", "mv", &err), PL_OK);
    const char *plan2 = "-- compare: c2 | mv | y | pitch_type | pitcher\n"
                        "-- compare: c3 | dv | y | pitch_type | pitcher\n"
                        "-- fit: bad2 | mv | no_such_column ~ x + (1 | pitcher)\n";
    n = 0;
    assert_int_equal(fit_plan_parse(plan2, "plan2.sql", s, 8, &n, &err), PL_OK);
    char *buf = NULL;
    size_t buflen = 0;
    FILE *mem = open_memstream(&buf, &buflen);
    assert_non_null(mem);
    assert_int_equal(fit_plan_run(db, s, n, NULL, mem, &st, &err), PL_EPARTIAL);
    fclose(mem);
    assert_int_equal(st.run, 2);
    assert_int_equal(st.failed, 1);
    assert_non_null(strstr(buf, "plan step bad2 (plan2.sql): not fitted")); /* the second connection's message */
    free(buf);
    assert_int_equal(count(db, "SELECT count(*) FROM fit a JOIN fit b ON a.label = 'c2' AND b.label = 'c3' "
                               "AND a.loglik = b.loglik AND a.data_hash = b.data_hash AND a.n_used = b.n_used"),
                     1);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE type = 'table'"), 0);
    /* The results of both connections are stored after the run in the plan's order: c3 (the
     * caller's connection) gets a larger id than c2 (the second one's), whichever finished
     * first, and a plan with them the other way round stores them the other way round. */
    assert_int_equal(count(db, "SELECT (SELECT id FROM fit WHERE label = 'c2') < (SELECT id FROM fit WHERE label = 'c3')"), 1);
    const char *plan3 = "-- compare: c3 | dv | y | pitch_type | pitcher\n"
                        "-- compare: c2 | mv | y | pitch_type | pitcher\n";
    n = 0;
    assert_int_equal(fit_plan_parse(plan3, "plan3.sql", s, 8, &n, &err), PL_OK);
    assert_int_equal(fit_plan_run(db, s, n, NULL, NULL, &st, &err), PL_OK);
    assert_int_equal(st.run, 2);
    assert_int_equal(count(db, "SELECT (SELECT id FROM fit WHERE label = 'c3') < (SELECT id FROM fit WHERE label = 'c2')"), 1);
    assert_int_equal(count(db, "SELECT count(*) FROM fit WHERE label IN ('c2', 'c3')"), 2);
    /* Many steps over the plan's own view and one over the database's: the second connection,
     * done with its own, takes steps of the plan's view too (made again on it); every result
     * is the same fit and the ids follow the plan. */
    const char *plan4 = "-- compare: q1 | dv | y | pitch_type | pitcher\n"
                        "-- fit: q2 | dv | y ~ x + (1 | pitcher)\n"
                        "-- compare: q3 | dv | y | pitch_type | pitcher\n"
                        "-- fit: q4 | dv | y ~ x + (1 | pitcher)\n"
                        "-- compare: p1 | mv | y | pitch_type | pitcher\n"
                        "-- compare: q5 | dv | y | pitch_type | pitcher\n"
                        "-- fit: q6 | dv | y ~ x + (1 | pitcher)\n"
                        "-- compare: q7 | dv | y | pitch_type | pitcher\n";
    n = 0;
    assert_int_equal(fit_plan_parse(plan4, "plan4.sql", s, 8, &n, &err), PL_OK);
    assert_int_equal(fit_plan_run(db, s, n, NULL, NULL, &st, &err), PL_OK);
    assert_int_equal(st.run, 8);
    assert_int_equal(count(db, "SELECT group_concat(label, ',') = 'q1,q2,q3,q4,p1,q5,q6,q7' FROM "
                               "(SELECT label FROM fit WHERE label IN ('q1','q2','q3','q4','p1','q5','q6','q7') ORDER BY id)"),
                     1);
    assert_int_equal(count(db, "SELECT count(*) FROM fit a JOIN fit b ON a.label = 'c3' AND b.label IN ('q1', 'q3', 'p1', 'q5', 'q7') "
                               "AND a.loglik = b.loglik AND a.data_hash = b.data_hash AND a.n_used = b.n_used"),
                     5);
    assert_int_equal(count(db, "SELECT count(DISTINCT printf('%.17g', loglik)) FROM fit WHERE label IN ('q2', 'q4', 'q6')"), 1);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE type = 'table'"), 0);
    assert_int_equal(count(db, "SELECT count(*) FROM sqlite_temp_master WHERE name = 'dv' AND type = 'view'"), 1);
    /* defer_store: computed, nothing written, id 0; fit_result_store writes it once. */
    int before = count(db, "SELECT count(*) FROM fit");
    fit_options_default(&fo);
    fo.label = "deferred";
    fo.defer_store = 1;
    r = NULL;
    assert_int_equal(fit_compare(db, "mv", "y", "pitch_type", "pitcher", &fo, &r, &err), PL_OK);
    assert_true(r->id == 0);
    assert_int_equal(count(db, "SELECT count(*) FROM fit"), before);
    assert_int_equal(fit_result_store(db, r, &err), PL_OK);
    assert_true(r->id > 0);
    assert_int_equal(count(db, "SELECT count(*) FROM fit a JOIN fit b ON a.label = 'deferred' AND b.label = 'c2' "
                               "AND a.loglik = b.loglik AND a.data_hash = b.data_hash AND a.n_used = b.n_used"),
                     1);
    assert_int_equal(fit_result_store(db, r, &err), PL_EUSAGE);
    assert_int_equal(count(db, "SELECT count(*) FROM fit"), before + 1);
    fit_result_free(r);
    db_close(db);
    tu_rmtree(dir);
}

static void test_temp_rewrite(void **state)
{
    (void)state;
    sqlite3 *db;
    assert_int_equal(sqlite3_open(":memory:", &db), SQLITE_OK);
    pl_err err;
    assert_int_equal(db_exec(db, "CREATE TABLE t(a); CREATE VIEW keep AS SELECT 1 AS k;", "t", &err), PL_OK);
    /* A file's DROP of a name that exists in main must not touch main. */
    assert_int_equal(fit_plan_exec_temp(db, "  drop  view if exists keep;\ncreate view keep AS SELECT 2 AS k;\n"
                                            "SELECT 'CREATE VIEW x' AS s;\n", "r.sql", &err), PL_OK);
    assert_int_equal(count(db, "SELECT count(*) FROM main.sqlite_master WHERE name = 'keep'"), 1);
    assert_int_equal(count(db, "SELECT k FROM keep"), 2);
    assert_int_equal(count(db, "SELECT k FROM main.keep"), 1);
    assert_int_equal(fit_plan_exec_temp(db, "CREATE VIEW broken AS SELEC 1;", "b.sql", &err), PL_EDB);
    assert_non_null(strstr(err.msg, "b.sql"));
    sqlite3_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_parse), cmocka_unit_test(test_run),
                                       cmocka_unit_test(test_temp_rewrite)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
