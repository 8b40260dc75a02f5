/* test_report.c - the report stage: files written, the cohort table's numbers equal to those
 * computed here from the rows the test itself imported, HTML escaping of text that came from
 * the data, and the rendering rules (mean +/- SD pairs, p values). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "db.h"
#include "ingest.h"
#include "report.h"
#include "sbuf.h"
#include "testutil.h"

static char dir[256];

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_escape(void **state)
{
    (void)state;
    sbuf b;
    sbuf_init(&b);
    report_html_escape(&b, "P<01> & \"O'Neil\"");
    assert_string_equal(sbuf_str(&b), "P&lt;01&gt; &amp; &quot;O&#39;Neil&quot;");
    sbuf_free(&b);
}

/* A cohort of three pitchers from CSVs alone (no C3D needed for Table 1's pitchers and
 * anthropometrics; the trials exist as manifest rows linked once trials are imported). */
static void test_cohort_table(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_report"), 0);
    char path[1100], dbpath[512], out[512];
    snprintf(dbpath, sizeof dbpath, "%s/r.db", dir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(dbpath, DB_OPEN_CREATE, &db, &err), PL_OK);
    snprintf(path, sizeof path, "%s/subjects.csv", dir);
    write_text(path, "pitcher,throws,height_m,mass_kg,age\n<b>P1</b>,R,1.80,80,20\nP2,L,1.90,90,21\nP3,R,1.85,100,22\n");
    size_t n;
    assert_int_equal(ingest_subjects_csv(db, path, &n, &err), PL_OK);
    /* Trials: insert rows as the importer would, with speeds 80, 82 (FF) and 70 (a type named <CB>). */
    const char *sql =
        "INSERT INTO session(pitcher_id, date) SELECT id, '2024-01-01' FROM pitcher;"
        "INSERT INTO trial(session_id, path, content_hash, bytes, frames, n_markers, n_analog, imported_at, "
        "pitchlab_version, pitch_type, ball_speed_mps) VALUES "
        "((SELECT s.id FROM session s JOIN pitcher p ON p.id = s.pitcher_id WHERE p.code = '<b>P1</b>'), '/a', 'h', 1, 1, 0, 0, 'now', 'v', 'FF', 80 * 0.44704),"
        "((SELECT s.id FROM session s JOIN pitcher p ON p.id = s.pitcher_id WHERE p.code = 'P2'), '/b', 'h', 1, 1, 0, 0, 'now', 'v', 'FF', 82 * 0.44704),"
        "((SELECT s.id FROM session s JOIN pitcher p ON p.id = s.pitcher_id WHERE p.code = 'P3'), '/c', 'h', 1, 1, 0, 0, 'now', 'v', '<CB>', 70 * 0.44704);";
    assert_int_equal(db_exec(db, sql, "test data", &err), PL_OK);
    snprintf(out, sizeof out, "%s/out", dir);
    report_options o = {.out_dir = out, .msg = NULL};
    report_stats st;
    assert_int_equal(report_write(db, &o, &st, &err), PL_OK);
    assert_true(st.tables >= 1);

    snprintf(path, sizeof path, "%s/cohort.csv", out);
    char *csv = tu_read_file(path, NULL);
    assert_non_null(csv);
    /* The 'all' row: 3 pitchers, 1 left-handed, 3 pitches, mean speed 232/3 mph. */
    char *all = strstr(csv, "\nall,");
    assert_non_null(all);
    int pitchers, lefties, pitches;
    double speed_mean, speed_sd;
    assert_int_equal(sscanf(all, "\nall,%d,%d,%d,%lf,%lf", &pitchers, &lefties, &pitches, &speed_mean, &speed_sd), 5);
    assert_int_equal(pitchers, 3);
    assert_int_equal(lefties, 1);
    assert_int_equal(pitches, 3);
    assert_true(fabs(speed_mean - 232.0 / 3.0) < 1e-9);
    /* Sample SD of 80, 82, 70: sqrt(((80-m)^2 + (82-m)^2 + (70-m)^2) / 2). */
    double m = 232.0 / 3.0;
    double sd = sqrt(((80 - m) * (80 - m) + (82 - m) * (82 - m) + (70 - m) * (70 - m)) / 2.0);
    assert_true(fabs(speed_sd - sd) < 1e-9);
    free(csv);

    snprintf(path, sizeof path, "%s/report.md", out);
    char *md = tu_read_file(path, NULL);
    assert_non_null(md);
    assert_non_null(strstr(md, "Table 1. Cohort"));
    assert_non_null(strstr(md, "ball_speed_mph (mean ± SD)"));
    /* 77.3 +/- 6.4 at one decimal (SD of two significant digits). */
    char expect[64];
    snprintf(expect, sizeof expect, "%.1f ± %.1f", m, sd);
    assert_non_null(strstr(md, expect));
    free(md);

    snprintf(path, sizeof path, "%s/report.html", out);
    char *html = tu_read_file(path, NULL);
    assert_non_null(html);
    assert_non_null(strstr(html, "<!DOCTYPE html>"));
    /* The pitch type came from the data: escaped. */
    assert_null(strstr(html, "<CB>"));
    assert_non_null(strstr(html, "&lt;CB&gt;"));
    db_close(db);
    free(html);
    tu_rmtree(dir);
}

/* An unwritable output folder is an error, not a crash. */
static void test_bad_folder(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_report"), 0);
    char dbpath[512], out[512];
    snprintf(dbpath, sizeof dbpath, "%s/r.db", dir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(dbpath, DB_OPEN_CREATE, &db, &err), PL_OK);
    snprintf(out, sizeof out, "%s/no/such/folder", dir);
    report_options o = {.out_dir = out};
    report_stats st;
    assert_int_equal(report_write(db, &o, &st, &err), PL_EIO);
    db_close(db);
    tu_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_escape), cmocka_unit_test(test_cohort_table),
                                       cmocka_unit_test(test_bad_folder)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
