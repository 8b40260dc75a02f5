/* test_fit_rows.c - the stages' view reader (src/fit/fit_fit_view.h) against its contract: NULL
 * rows dropped and counted, numbers and text kept apart, a mixed column made text with its
 * numbers written as R prints them, equal texts one pooled copy, the empty string a value,
 * columns named twice read once, rows in the view's order across many growth steps (enough
 * rows for the huge-page blocks of stats/bigmem.h), more columns than one SQL function call
 * takes, and SQL errors returned; plus bigmem's
 * own promises (zeroed, contents kept on growth, freed with free). */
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
#include "fit/fit_view.h"
#include "stats/bigmem.h"

static sqlite3 *mem_db(const char *sql)
{
    sqlite3 *db = NULL;
    assert_int_equal(sqlite3_open(":memory:", &db), SQLITE_OK);
    assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
    return db;
}

static void test_cells(void **state)
{
    (void)state;
    sqlite3 *db = mem_db("CREATE TABLE t(y REAL, g TEXT, mixed, k INTEGER, \"q\"\"uote\" TEXT);"
                         "INSERT INTO t VALUES (1.5, 'P1', 2, 10, 'a'), (2.5, 'P1', 'x', 20, 'b'),"
                         " (NULL, 'P2', 3, 30, 'c'), (3.5, '', 0.25, 40, 'd'), (4.5, 'P2', 'x', NULL, 'e'),"
                         " (5.5, 'P1', 1e6, 50, 'f');"
                         "CREATE VIEW v AS SELECT * FROM t;");
    fit_view_rows vr;
    fit_view_rows_init(&vr);
    assert_int_equal(fit_view_rows_add(&vr, "y"), 0);
    assert_int_equal(fit_view_rows_add(&vr, "g"), 0);
    assert_int_equal(fit_view_rows_add(&vr, "mixed"), 0);
    assert_int_equal(fit_view_rows_add(&vr, "y"), 0); /* named twice: one column */
    assert_int_equal(fit_view_rows_add(&vr, "k"), 0);
    assert_int_equal(fit_view_rows_add(&vr, "q\"uote"), 0);
    assert_int_equal(vr.ncol, 5);
    assert_int_equal(fit_view_rows_find(&vr, "k"), 3);
    assert_int_equal(fit_view_rows_find(&vr, "nope"), 5);
    pl_err err;
    assert_int_equal(fit_view_rows_read(db, "v", &vr, &err), PL_OK);
    /* Rows 3 (y NULL) and 5 (k NULL) dropped. */
    assert_int_equal(vr.n, 4);
    assert_int_equal(vr.dropped, 2);
    const fit_view_col *y = &vr.col[0], *g = &vr.col[1], *mx = &vr.col[2], *k = &vr.col[3], *q = &vr.col[4];
    assert_false(y->is_text);
    assert_null(y->text);
    double ys[4] = {1.5, 2.5, 3.5, 5.5};
    for (size_t i = 0; i < 4; i++)
        assert_true(y->num[i] == ys[i]);
    assert_false(k->is_text);
    assert_true(k->num[0] == 10 && k->num[3] == 50);
    /* Text: equal values are one pooled pointer; the empty string is a value. */
    assert_true(g->is_text);
    assert_null(g->num);
    assert_string_equal(g->text[0], "P1");
    assert_ptr_equal(g->text[0], g->text[1]);
    assert_ptr_equal(g->text[0], g->text[3]);
    assert_string_equal(g->text[2], "");
    assert_int_equal(strpool_count(g->pool), 2);
    /* Mixed: text as a whole, numbers written as R prints them, num NAN at the text cells. */
    assert_true(mx->is_text);
    assert_string_equal(mx->text[0], "2");
    assert_string_equal(mx->text[1], "x");
    assert_string_equal(mx->text[2], "0.25");
    assert_string_equal(mx->text[3], "1e+06");
    assert_true(mx->num[0] == 2 && isnan(mx->num[1]) && mx->num[2] == 0.25);
    assert_string_equal(q->text[3], "f");
    fit_view_rows_free(&vr);
    assert_int_equal(vr.ncol, 0);
    /* A text cell first, then numbers: the numbers' earlier text cells read NAN. */
    assert_int_equal(sqlite3_exec(db, "CREATE TABLE u(m); INSERT INTO u VALUES ('a'), (1), (2);", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(fit_view_rows_add(&vr, "m"), 0);
    assert_int_equal(fit_view_rows_read(db, "u", &vr, &err), PL_OK);
    assert_true(isnan(vr.col[0].num[0]) && vr.col[0].num[2] == 2);
    assert_string_equal(vr.col[0].text[0], "a");
    assert_string_equal(vr.col[0].text[1], "1");
    fit_view_rows_free(&vr);
    sqlite3_close(db);
}

static void test_many_rows(void **state)
{
    (void)state;
    /* 300,000 rows: several doublings from 4,096, and columns of 2.4 MB
     * (above STATS_BIGMEM_MIN_BYTES) grown across the plain / huge-page boundary. */
    sqlite3 *db = mem_db("CREATE TABLE t(i INTEGER, g TEXT);"
                         "WITH RECURSIVE c(i) AS (SELECT 0 UNION ALL SELECT i + 1 FROM c WHERE i < 299999)"
                         " INSERT INTO t SELECT i, 'G' || (i / 35) FROM c;");
    fit_view_rows vr;
    fit_view_rows_init(&vr);
    assert_int_equal(fit_view_rows_add(&vr, "i"), 0);
    assert_int_equal(fit_view_rows_add(&vr, "g"), 0);
    pl_err err;
    assert_int_equal(fit_view_rows_read(db, "t", &vr, &err), PL_OK);
    assert_int_equal(vr.n, 300000);
    assert_int_equal(vr.dropped, 0);
    int ok = 1;
    char want[32];
    for (size_t i = 0; i < vr.n; i++) {
        ok &= vr.col[0].num[i] == (double)i;
        snprintf(want, sizeof want, "G%zu", i / 35);
        ok &= strcmp(vr.col[1].text[i], want) == 0;
    }
    assert_true(ok);
    assert_int_equal(strpool_count(vr.col[1].pool), (300000 + 34) / 35);
    fit_view_rows_free(&vr);
    sqlite3_close(db);
}

static void test_errors(void **state)
{
    (void)state;
    sqlite3 *db = mem_db("CREATE TABLE t(a);");
    fit_view_rows vr;
    fit_view_rows_init(&vr);
    pl_err err;
    assert_int_not_equal(fit_view_rows_read(db, "t", &vr, &err), PL_OK); /* no columns */
    assert_int_equal(fit_view_rows_add(&vr, "a"), 0);
    assert_int_not_equal(fit_view_rows_read(db, "missing", &vr, &err), PL_OK);
    assert_non_null(strstr(err.msg, "missing"));
    fit_view_rows_free(&vr);
    /* An empty table reads zero rows without error. */
    assert_int_equal(fit_view_rows_add(&vr, "a"), 0);
    assert_int_equal(fit_view_rows_read(db, "t", &vr, &err), PL_OK);
    assert_int_equal(vr.n, 0);
    fit_view_rows_free(&vr);
    sqlite3_close(db);
}

static void test_wide(void **state)
{
    (void)state;
    /* More columns than one SQL function call takes (SQLite's argument limit): read cell by
     * cell, with the same contract. */
    enum { W = 300 };
    sqlite3 *db = mem_db("SELECT 1;");
    int lim = sqlite3_limit(db, SQLITE_LIMIT_FUNCTION_ARG, -1);
    assert_true(lim < W);
    char *sql = malloc(16 * W + 256);
    assert_non_null(sql);
    size_t at = (size_t)sprintf(sql, "CREATE TABLE w(");
    for (int c = 0; c < W; c++)
        at += (size_t)sprintf(sql + at, "%sc%d", c ? ", " : "", c);
    at += (size_t)sprintf(sql + at, "); INSERT INTO w VALUES (");
    for (int c = 0; c < W; c++)
        at += (size_t)sprintf(sql + at, c ? ", %d" : "'t%d'", c);
    at += (size_t)sprintf(sql + at, "), (");
    for (int c = 0; c < W; c++)
        at += (size_t)sprintf(sql + at, c == W - 1 ? ", NULL" : c ? ", %d" : "'u%d'", c + 1000);
    sprintf(sql + at, ");");
    assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
    free(sql);
    fit_view_rows vr;
    fit_view_rows_init(&vr);
    char name[16];
    for (int c = 0; c < W; c++) {
        snprintf(name, sizeof name, "c%d", c);
        assert_int_equal(fit_view_rows_add(&vr, name), 0);
    }
    pl_err err;
    assert_int_equal(fit_view_rows_read(db, "w", &vr, &err), PL_OK);
    assert_int_equal(vr.n, 1);
    assert_int_equal(vr.dropped, 1);
    assert_string_equal(vr.col[0].text[0], "t0");
    assert_true(vr.col[W - 1].num[0] == W - 1);
    assert_false(vr.col[7].is_text);
    fit_view_rows_free(&vr);
    sqlite3_close(db);
}

static void test_bigmem(void **state)
{
    (void)state;
    size_t n = (STATS_BIGMEM_MIN_BYTES / sizeof(double)) * 3 + 5; /* not a whole number of 2 MiB pages */
    double *z = stats_bigmem_calloc(n, sizeof *z);
    assert_non_null(z);
    int zero = 1;
    for (size_t i = 0; i < n; i++)
        zero &= z[i] == 0.0;
    assert_true(zero);
    /* Grown from a plain block to a huge-page one and again: contents kept. */
    size_t small = 1000;
    double *g = stats_bigmem_alloc(small * sizeof *g);
    assert_non_null(g);
    for (size_t i = 0; i < small; i++)
        g[i] = (double)i;
    g = stats_bigmem_realloc(g, small * sizeof *g, n * sizeof *g);
    assert_non_null(g);
    for (size_t i = small; i < n; i++)
        g[i] = (double)i;
    double *h = stats_bigmem_realloc(g, n * sizeof *g, 2 * n * sizeof *g);
    assert_non_null(h);
    int kept = 1;
    for (size_t i = 0; i < n; i++)
        kept &= h[i] == (double)i;
    assert_true(kept);
    /* An ordinary malloc block: realloc and free work on it. */
    double *r = realloc(h, (2 * n + 1) * sizeof *r);
    assert_non_null(r);
    assert_true(r[n - 1] == (double)(n - 1));
    free(r);
    free(z);
    assert_null(stats_bigmem_calloc(SIZE_MAX / 2, 4)); /* overflow */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cells),
        cmocka_unit_test(test_many_rows),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_wide),
        cmocka_unit_test(test_bigmem),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
