/* test_report.c - the report stage: files written, the cohort table's numbers equal to those
 * computed here from the rows the test itself imported, escaping of text that came from the
 * data (HTML, Markdown, CSV), the number formatter against hand-written strings, the
 * comparison layout (every pair of the pitch types, turned to the column order) from fit rows
 * the test writes itself, the note naming a missing plan step, the database file
 * byte-identical before and after the report, and a started PDF printer whose browser fails
 * falling back to the one-shot run. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "base/db.h"
#include "ingest/ingest.h"
#include "pdf.h"
#include "report.h"
#include "base/sbuf.h"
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
    report_options o = {.out_dir = out, .msg = NULL, .no_pdf = 1};
    report_stats st;
    assert_int_equal(report_write(db, &o, &st, &err), PL_OK);
    assert_true(st.tables >= 1);

    snprintf(path, sizeof path, "%s/cohort.csv", out);
    char *csv = tu_read_file(path, NULL);
    assert_non_null(csv);
    /* The 'all' row: 3 pitchers, 1 left-handed, 3 pitches, mean speed 232/3 mph. */
    char *all = strstr(csv, "\n\"all\",");
    assert_non_null(all);
    int pitchers, lefties, pitches;
    double speed_mean, speed_sd;
    assert_int_equal(sscanf(all, "\n\"all\",%d,%d,%d,%lf,%lf", &pitchers, &lefties, &pitches, &speed_mean, &speed_sd), 5);
    /* Text from the data stays raw in CSV, quoted. */
    assert_non_null(strstr(csv, "\n\"<CB>\","));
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
    assert_non_null(strstr(md, "Ball speed (mph), mean ± SD"));
    /* 77.3 +/- 6.4: three significant digits of the mean, the SD at the same decimals. */
    char expect[64];
    snprintf(expect, sizeof expect, "%.1f ± %.1f", m, sd);
    assert_non_null(strstr(md, expect));
    /* Markdown: the pitch type's markup is text, not inline HTML. */
    assert_null(strstr(md, "<CB>"));
    assert_non_null(strstr(md, "&lt;CB&gt;"));
    assert_null(strstr(md, "<b>"));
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


static void test_format(void **state)
{
    (void)state;
    char b[64];
    struct { double v; const char *want; } num[] = {
        {-2.004, "-2.00"}, {0.139, "0.139"}, {83.456, "83.5"}, {5230.4, "5230"}, {0.0012345, "0.00123"},
        {-173.54, "-174"}, {-0.0001, "-0.000100"}, {0, "0.00"}, {NAN, "-"}, {-0.0004, "-0.000400"}};
    for (size_t i = 0; i < sizeof num / sizeof num[0]; i++) {
        report_format_number(b, sizeof b, num[i].v);
        assert_string_equal(b, num[i].want);
    }
    struct { double p; const char *want; } ps[] = {{0.0004, "< 0.001"}, {0.001, "0.001"}, {0.0386, "0.039"},
                                                    {0.5, "0.500"}, {1, "1.000"}, {INFINITY, "-"}};
    for (size_t i = 0; i < sizeof ps / sizeof ps[0]; i++) {
        report_format_p(b, sizeof b, ps[i].p);
        assert_string_equal(b, ps[i].want);
    }
    report_format_mean_sd(b, sizeof b, 83.52, 18.44);
    assert_string_equal(b, "83.5 ± 18.4");
    report_format_mean_sd(b, sizeof b, 1.8532, 0.0521);
    assert_string_equal(b, "1.85 ± 0.05");
    report_format_mean_sd(b, sizeof b, 0.1392, 0.0204);
    assert_string_equal(b, "0.139 ± 0.020");
    report_format_mean_sd(b, sizeof b, 2.0, 14.26);
    assert_string_equal(b, "2.0 ± 14.3");
    report_format_mean_sd(b, sizeof b, 9.94, NAN);
    assert_string_equal(b, "9.94");
}

static void test_md_escape(void **state)
{
    (void)state;
    sbuf b;
    sbuf_init(&b);
    report_md_escape(&b, "<script>a|b*c_d</script> & [x](y) `z`\n#");
    assert_string_equal(sbuf_str(&b), "&lt;script&gt;a\\|b\\*c\\_d&lt;/script&gt; &amp; \\[x\\](y) \\`z\\` \\#");
    sbuf_reset(&b);
    report_csv_field(&b, "<script>\"x\",y");
    assert_string_equal(sbuf_str(&b), "\"<script>\"\"x\"\",y\"");
    sbuf_free(&b);
}

/* The fit rows of a pitch-type comparison as fit_compare stores them, written by hand: levels
 * in sort order (CB, FF, SL), contrasts "CB - FF", "CB - SL", "FF - SL". */
static void insert_compare(sqlite3 *db, const char *label)
{
    char sql[4096];
    snprintf(sql, sizeof sql,
             "INSERT INTO fit(label, kind, view_name, formula, options, data_hash, n_used, n_dropped, reml, ddf_method, "
             "converged, singular, optimizer, pitchlab_version, created_at) VALUES ('%s', 'compare', 'pitch_dataset', "
             "'y ~ pitch_type + (1 | pitcher)', '{}', 'h', 30, 0, 1, 'satterthwaite', 1, 0, 'bobyqa', 'v', 'now');"
             "INSERT INTO fit_level_summary(fit_id, factor, ord, level, n_groups, n_obs, mean, sd) VALUES "
             "(last_insert_rowid(), 'pitch_type', 0, 'CB', 10, 10, 79.44, 17.61),"
             "((SELECT max(id) FROM fit), 'pitch_type', 1, 'FF', 10, 11, 83.52, 18.44),"
             "((SELECT max(id) FROM fit), 'pitch_type', 2, 'SL', 9, 9, 81.07, 16.93);"
             "INSERT INTO fit_pairwise(fit_id, method, factor, ord, contrast, estimate, std_error, df, t_value, p_value, "
             "p_tukey, lower_cl, upper_cl) VALUES "
             "((SELECT max(id) FROM fit), 'satterthwaite', 'pitch_type', 0, 'CB - FF', -4.12, 1.1, 20, -3.7, 0.0014, 0.0039, -6.41, -1.83),"
             "((SELECT max(id) FROM fit), 'satterthwaite', 'pitch_type', 1, 'CB - SL', -1.63, 1.2, 20, -1.3, 0.208, 0.431, -4.13, 0.87),"
             "((SELECT max(id) FROM fit), 'satterthwaite', 'pitch_type', 2, 'FF - SL', 2.49, 1.1, 20, 2.2, 0.0386, 0.0912, 0.20, 4.78);",
             label);
    pl_err err;
    assert_int_equal(db_exec(db, sql, "fit rows", &err), PL_OK);
}

static char *file_bytes(const char *path, size_t *len)
{
    char *b = tu_read_file(path, len);
    assert_non_null(b);
    return b;
}

static void test_compare_and_read_only(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_report"), 0);
    char dbpath[512], out[512], path[1100];
    snprintf(dbpath, sizeof dbpath, "%s/c.db", dir);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(dbpath, DB_OPEN_CREATE, &db, &err), PL_OK);
    insert_compare(db, "t4_net");
    db_close(db);

    size_t len0, len1;
    char *before = file_bytes(dbpath, &len0);
    assert_int_equal(db_open(dbpath, 0, &db, &err), PL_OK);
    snprintf(out, sizeof out, "%s/out", dir);
    report_options o = {.out_dir = out, .no_pdf = 1};
    report_stats st;
    assert_int_equal(report_write(db, &o, &st, &err), PL_OK);
    /* Nothing the report did reached the main database. */
    assert_int_equal(sqlite3_total_changes(db), 0);
    db_close(db);
    char *after = file_bytes(dbpath, &len1);
    assert_int_equal(len0, len1);
    assert_memory_equal(before, after, len0);
    free(before);
    free(after);

    snprintf(path, sizeof path, "%s/report.md", out);
    char *md = file_bytes(path, NULL);
    char *t4 = strstr(md, "## Table 4.");
    assert_non_null(t4);
    char *t5 = strstr(t4, "## Table 5.");
    assert_non_null(t5);
    *t5 = '\0';
    /* Column order FF, SL, CB (report_pitch_type): every pair left minus right, the stored
     * "CB - FF" and "CB - SL" turned round with sign and interval. */
    char *ff = strstr(t4, "FF mean"), *sl = strstr(t4, "SL mean"), *cb = strstr(t4, "CB mean");
    assert_true(ff && sl && cb && ff < sl && sl < cb);
    char *row = strstr(t4, "| FF - SL | 2.49 | 0.20 to 4.78 | 0.039 | 0.091 |");
    assert_non_null(row);
    assert_non_null(strstr(t4, "| FF - CB | 4.12 | 1.83 to 6.41 | 0.001 | 0.004 |"));
    assert_non_null(strstr(t4, "| SL - CB | 1.63 | -0.87 to 4.13 | 0.208 | 0.431 |"));
    assert_null(strstr(t4, "CB - FF"));
    assert_null(strstr(t4, "CB - SL"));
    assert_non_null(strstr(t4, "83.5 ± 18.4 | 11 (10)"));
    /* The two other sources of Table 4 have no fit, and the view has no rows to fit them on:
     * the report names their steps and says why, and does not send the reader to fit --plan. */
    char *why = strstr(t4, "Rows missing: these plan steps cannot be fitted, their view has no usable rows: "
                           "t4\\_drive (no row of pitch\\_dataset has peak\\_gh\\_ir\\_drive\\_nm, pitch\\_type and "
                           "pitcher), t4\\_newton (no row of pitch\\_dataset has newton\\_peak\\_gh\\_ir\\_net\\_nm, "
                           "pitch\\_type and pitcher).");
    assert_non_null(why);
    char *end = strchr(why, '\n');
    assert_non_null(end);
    *end = '\0';
    assert_null(strstr(why, "fit --plan"));
    *end = '\n';
    free(md);

    /* In HTML the row group of a quantity and its pairs is a tbody of its own (a printed page
     * breaks between groups): the pitchlab row with its 3 pairs, then the published rows. */
    snprintf(path, sizeof path, "%s/report.html", out);
    char *html = file_bytes(path, NULL);
    /* Every anchor is unique (the table of contents links to each table and figure: Tables 4,
     * 4b and 4b (lower body) once shared "table-4"). */
    {
        const char *ids[512];
        size_t lens[512], n_ids = 0;
        for (const char *q = strstr(html, " id=\""); q && n_ids < 512; q = strstr(q + 1, " id=\"")) {
            ids[n_ids] = q + 5;
            lens[n_ids] = strcspn(q + 5, "\"");
            for (size_t j = 0; j < n_ids; j++)
                if (lens[j] == lens[n_ids] && memcmp(ids[j], ids[n_ids], lens[j]) == 0)
                    fail_msg("anchor %.*s appears twice in report.html", (int)lens[j], ids[j]);
            n_ids++;
        }
        assert_true(n_ids > 3);
    }
    char *sec = strstr(html, "<section class=\"table\" id=\"table-4\">");
    assert_non_null(sec);
    char *sec_end = strstr(sec, "</section>");
    assert_non_null(sec_end);
    *sec_end = '\0';
    int tbodies = 0;
    for (char *q = strstr(sec, "<tbody>"); q; q = strstr(q + 1, "<tbody>"))
        tbodies++;
    assert_int_equal(tbodies, 2);
    assert_non_null(strstr(sec, "<td rowspan=\"3\" class=\"row\">pitchlab, Lagrangian net</td>"));
    free(html);

    snprintf(path, sizeof path, "%s/peak_ir.csv", out);
    char *csv = file_bytes(path, NULL);
    assert_non_null(strstr(csv, "\"FF - CB\",4.1200000000000001,1.8300000000000001,6.4100000000000001"));
    free(csv);
    tu_rmtree(dir);
}

/* Without chromium on PATH the PDF is refused with a message saying what to install. */
static void test_pdf_without_chromium(void **state)
{
    (void)state;
    const char *old = getenv("PATH");
    char *saved = old ? strdup(old) : NULL;
    setenv("PATH", "/nonexistent_pitchlab_path", 1);
    char why[256];
    assert_int_equal(pdf_from_html("/tmp/none.html", "/tmp/none.pdf", why, sizeof why), PDF_ENOTFOUND);
    assert_non_null(strstr(why, "apt-get install chromium"));
    if (saved)
        setenv("PATH", saved, 1);
    else
        unsetenv("PATH");
    free(saved);
}

/* An unwritable output folder is an error, not a crash. */
/* A started printer whose browser fails (here a stand-in `chromium` on PATH that ends at
 * once in pipe mode) falls back to the one-shot run: the stand-in writes a PDF when asked
 * with --print-to-pdf, and without one the failure says Chromium wrote none. */
static void test_printer_fallback(void **state)
{
    (void)state;
    char d2[256], bin[400], script[500], html[400], pdf[400];
    assert_int_equal(tu_mkdtemp(d2, sizeof d2, "test_report_printer"), 0);
    snprintf(bin, sizeof bin, "%s/bin", d2);
    assert_int_equal(mkdir(bin, 0755), 0);
    snprintf(script, sizeof script, "%s/chromium", bin);
    snprintf(html, sizeof html, "%s/r.html", d2);
    snprintf(pdf, sizeof pdf, "%s/r.pdf", d2);
    write_text(html, "<!DOCTYPE html><html><body><p>x</p></body></html>\n");
    const char *old = getenv("PATH");
    char *saved = old ? strdup(old) : NULL;
    setenv("PATH", bin, 1);
    for (int writes = 1; writes >= 0; writes--) {
        write_text(script, writes ? "#!/bin/sh\nfor a in \"$@\"; do case \"$a\" in --print-to-pdf=*) "
                                    "printf '%%PDF-stand-in\\n' > \"${a#--print-to-pdf=}\";; esac; done\nexit 0\n"
                                  : "#!/bin/sh\nexit 0\n");
        assert_int_equal(chmod(script, 0755), 0);
        remove(pdf);
        pdf_printer *p = pdf_printer_start();
        assert_non_null(p);
        char why[512] = "";
        int rc = pdf_printer_print(p, html, pdf, why, sizeof why);
        if (writes) {
            assert_int_equal(rc, PDF_OK);
            char *text = file_bytes(pdf, NULL);
            assert_non_null(text);
            assert_string_equal(text, "%PDF-stand-in\n");
            free(text);
        } else {
            assert_int_equal(rc, PDF_EFAILED);
            assert_non_null(strstr(why, "wrote no PDF"));
        }
    }
    /* Without a browser there is no printer, and printing without one says what to install. */
    setenv("PATH", "/nonexistent_pitchlab_path", 1);
    assert_null(pdf_printer_start());
    char why[512];
    assert_int_equal(pdf_printer_print(NULL, html, pdf, why, sizeof why), PDF_ENOTFOUND);
    assert_non_null(strstr(why, "apt-get install chromium"));
    pdf_printer_free(NULL);
    if (saved)
        setenv("PATH", saved, 1);
    else
        unsetenv("PATH");
    free(saved);
    assert_int_equal(tu_rmtree(d2), 0);
}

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
    report_options o = {.out_dir = out, .no_pdf = 1};
    report_stats st;
    assert_int_equal(report_write(db, &o, &st, &err), PL_EIO);
    db_close(db);
    tu_rmtree(dir);
}

/* report.md with its "Generated <time>" lines cut (the only text that changes between runs). */
static char *md_without_time(const char *out)
{
    char path[600];
    snprintf(path, sizeof path, "%s/report.md", out);
    char *md = tu_read_file(path, NULL);
    assert_non_null(md);
    char *g;
    while ((g = strstr(md, "Generated ")) != NULL) {
        char *end = strchr(g, '\n');
        memmove(g, end ? end : g + strlen(g), strlen(end ? end : g + strlen(g)) + 1);
    }
    return md;
}

/* The figures are drawn on a second connection while the tables are written; the document
 * is the same when that connection cannot be opened (the database file renamed under the
 * open one: the figures are then drawn on the caller's connection) and when the caller holds
 * a transaction (no second connection is tried). */
static void test_figures_connection(void **state)
{
    (void)state;
    char d2[256], dbpath[512], moved[512], out[3][512];
    assert_int_equal(tu_mkdtemp(d2, sizeof d2, "test_report_fig"), 0);
    snprintf(dbpath, sizeof dbpath, "%s/f.db", d2);
    snprintf(moved, sizeof moved, "%s/moved.db", d2);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(dbpath, DB_OPEN_CREATE, &db, &err), PL_OK);
    report_stats st[3];
    for (int k = 0; k < 3; k++) {
        snprintf(out[k], sizeof out[k], "%s/out%d", d2, k);
        report_options o = {.out_dir = out[k], .msg = NULL, .no_pdf = 1};
        if (k == 1)
            assert_int_equal(rename(dbpath, moved), 0);
        if (k == 2)
            assert_int_equal(db_exec(db, "BEGIN", "test", &err), PL_OK);
        assert_int_equal(report_write(db, &o, &st[k], &err), PL_OK);
    }
    assert_int_equal(db_exec(db, "COMMIT", "test", &err), PL_OK);
    char *md0 = md_without_time(out[0]), *md1 = md_without_time(out[1]), *md2 = md_without_time(out[2]);
    assert_non_null(strstr(md0, "## Figures"));
    /* Without cycle curves every figure file writes its note, under the heading, before the
     * plan section that follows the figures. */
    const char *fig = strstr(md0, "## Figures"), *plan = strstr(md0, "## Study plan");
    assert_non_null(plan);
    assert_true(plan > fig);
    int notes = 0;
    for (const char *p = fig; (p = strstr(p, "No figure: no pitch-cycle curves")) != NULL && p < plan; p++)
        notes++;
    assert_true(notes >= 7); /* reports/91..98: seven figure files */
    assert_string_equal(md0, md1);
    assert_string_equal(md0, md2);
    for (int k = 1; k < 3; k++) {
        assert_int_equal(st[k].figures, st[0].figures);
        assert_int_equal(st[k].tables, st[0].tables);
    }
    free(md0);
    free(md1);
    free(md2);
    db_close(db);
    assert_int_equal(tu_rmtree(d2), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_escape), cmocka_unit_test(test_format),
                                       cmocka_unit_test(test_md_escape), cmocka_unit_test(test_cohort_table),
                                       cmocka_unit_test(test_compare_and_read_only), cmocka_unit_test(test_pdf_without_chromium),
                                       cmocka_unit_test(test_printer_fallback),
                                       cmocka_unit_test(test_bad_folder), cmocka_unit_test(test_figures_connection)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
