/* test_db.c - the database foundation: creation, marking, migrations, refusal of foreign
 * files, model parameters and their hash, the error table, the content hash. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/db.h"
#include "base/err.h"
#include "base/hash.h"
#include "testutil.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_db");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static void path_in_tmp(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", tmpdir, name); }

static int query_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    int v = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return v;
}

static void test_create_marks_and_migrates(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "new.db");
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, 0, &db, &err), PL_ENOTFOUND); /* no create flag: refused */
    assert_non_null(strstr(err.msg, "pitchlab init"));
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_int_equal(query_int(db, "PRAGMA application_id"), 0x504C4142);
    assert_int_equal(query_int(db, "PRAGMA user_version"), db_schema_version());
    assert_true(db_schema_version() >= 2);
    assert_int_equal(query_int(db, "PRAGMA foreign_keys"), 1);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_string_equal((const char *)sqlite3_column_text(st, 0), "wal");
    sqlite3_finalize(st);
    /* The tables later stages rely on exist under their issue-given names. */
    const char *tables[] = {"pitcher", "anthropometrics", "session", "trial", "marker", "analog_channel",
                            "event", "import_error", "model_param", "force_platform", "c3d_parameter"};
    for (size_t i = 0; i < sizeof tables / sizeof tables[0]; i++)
        assert_true(db_relation_exists(db, tables[i]));
    assert_true(db_column_exists(db, "trial", "ball_speed_mps"));
    assert_false(db_column_exists(db, "trial", "no_such_column"));
    assert_false(db_relation_exists(db, "trial; DROP TABLE trial"));
    assert_true(db_relation_exists(db, "pitch_trial"));
    db_close(db);
    /* Re-opening applies nothing twice. */
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    assert_int_equal(query_int(db, "SELECT count(*) FROM model_param WHERE name = 'filter_cutoff_hz'"), 1);
    db_close(db);
}

/* The bulk-write checkpoint interval is 64 MiB of WAL whatever the page size: 4,096 pages of
 * the 16 KiB a new database gets, 16,384 of a file made with 4 KiB pages; off, SQLite's 1,000. */
static void test_bulk_checkpoint(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "bulk.db");
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_int_equal(query_int(db, "PRAGMA page_size"), 16384);
    db_bulk_writes(db, 1);
    assert_int_equal(query_int(db, "PRAGMA wal_autocheckpoint"), 4096);
    db_bulk_writes(db, 0);
    assert_int_equal(query_int(db, "PRAGMA wal_autocheckpoint"), 1000);
    db_close(db);
    path_in_tmp(path, sizeof path, "bulk4k.db");
    assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
    assert_int_equal(sqlite3_exec(db, "PRAGMA page_size = 4096; CREATE TABLE t(x)", NULL, NULL, NULL), SQLITE_OK);
    db_bulk_writes(db, 1);
    assert_int_equal(query_int(db, "PRAGMA wal_autocheckpoint"), 16384);
    sqlite3_close(db);
}

static void test_refuses_foreign_files(void **state)
{
    (void)state;
    char path[300];
    sqlite3 *db;
    pl_err err;
    /* An SQLite database of another application. */
    path_in_tmp(path, sizeof path, "other.db");
    assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
    assert_int_equal(sqlite3_exec(db, "CREATE TABLE x(a)", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(db);
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_ENOTDB);
    assert_null(db);
    /* A text file. */
    path_in_tmp(path, sizeof path, "text.db");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    for (int i = 0; i < 100; i++)
        fputs("this is not a database at all\n", f);
    fclose(f);
    assert_int_not_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_null(db);
    /* A pitchlab database from a newer pitchlab. */
    path_in_tmp(path, sizeof path, "newer.db");
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    char sql[64];
    snprintf(sql, sizeof sql, "PRAGMA user_version = %d", db_schema_version() + 1);
    assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
    db_close(db);
    assert_int_equal(db_open(path, 0, &db, &err), PL_ENOTDB);
    assert_non_null(strstr(err.msg, "newer"));
}

static void test_params(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "param.db");
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    double v;
    /* Defaults are MODEL.md's. */
    assert_int_equal(db_param_double(db, "filter_cutoff_hz", &v, &err), PL_OK);
    assert_true(v == 15.0);
    assert_int_equal(db_param_double(db, "mass_fraction_upper_arm_clauser", &v, &err), PL_OK);
    assert_true(v == 0.0263);
    assert_int_equal(db_param_double(db, "muscle_triceps_pcsa_cm2", &v, &err), PL_OK);
    assert_true(v == 40.0);
    char text[32];
    assert_int_equal(db_param_text(db, "segment_table", text, sizeof text, &err), PL_OK);
    assert_string_equal(text, "clauser");
    assert_int_equal(db_param_double(db, "segment_table", &v, &err), PL_ENOTFOUND);
    assert_int_equal(db_param_double(db, "no_such_param", &v, &err), PL_ENOTFOUND);
    /* Every parameter has a unit and a source. */
    assert_int_equal(query_int(db, "SELECT count(*) FROM model_param WHERE unit = '' OR source = ''"), 0);
    /* The hash changes with a value and comes back with it. */
    char h0[33], h1[33], h2[33];
    assert_int_equal(db_param_set_hash(db, h0, &err), PL_OK);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET value = 12.5 WHERE name = 'filter_cutoff_hz'", NULL,
                                  NULL, NULL), SQLITE_OK);
    assert_int_equal(db_param_set_hash(db, h1, &err), PL_OK);
    assert_string_not_equal(h0, h1);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET value = 15 WHERE name = 'filter_cutoff_hz'", NULL,
                                  NULL, NULL), SQLITE_OK);
    assert_int_equal(db_param_set_hash(db, h2, &err), PL_OK);
    assert_string_equal(h0, h2);
    db_close(db);
}

static void test_error_table(void **state)
{
    (void)state;
    for (int c = 0; c < PL_ECOUNT; c++) {
        assert_non_null(pl_strerror(c));
        assert_string_not_equal(pl_strerror(c), "unknown error");
    }
    assert_string_equal(pl_strerror(PL_ECOUNT), "unknown error");
    assert_string_equal(pl_strerror(-3), "unknown error");
    pl_err e;
    assert_int_equal(pl_fail(&e, PL_ECSV, "%s:%d: bad", "x.csv", 7), PL_ECSV);
    assert_string_equal(e.msg, "x.csv:7: bad");
    assert_int_equal(pl_exit_status(PL_OK), 0);
    assert_int_equal(pl_exit_status(PL_EUSAGE), 2);
    assert_int_equal(pl_exit_status(PL_EPARTIAL), 1);
}

/* The content hash: deterministic, sensitive to every byte and to the length (a bit flip at
 * any position of a 1,000-byte buffer changes it, and so does a zero byte appended). */
static void test_hash(void **state)
{
    (void)state;
    unsigned char buf[1001];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (unsigned char)(i * 131u + 7u);
    char h[33], g[33];
    hash128_hex(buf, 1000, h);
    hash128_hex(buf, 1000, g);
    assert_string_equal(h, g);
    assert_int_equal(strlen(h), 32);
    for (size_t i = 0; i < 1000; i += 37) {
        buf[i] ^= 0x10;
        hash128_hex(buf, 1000, g);
        assert_string_not_equal(h, g);
        buf[i] ^= 0x10;
    }
    buf[1000] = 0;
    hash128_hex(buf, 1001, g);
    assert_string_not_equal(h, g);
    hash128_hex(buf, 0, g);
    assert_int_equal(strlen(g), 32);
}

/* The hash given in pieces equals the hash of the whole, for every split of the bytes into
 * three pieces, and both equal the values the one-piece hash gave before the piecewise form
 * existed (computed by the hash.c of that day, so stored file hashes stay valid). */
static void test_hash_pieces(void **state)
{
    (void)state;
    unsigned char buf[1000];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (unsigned char)(i * 37u + 11u);
    static const struct {
        size_t len;
        const char *hex;
    } known[] = {{0, "c3f49c40543bf2b7c001f26eaae4d7e5"},   {1, "f9f498b48a08215e1450ac73278cccc0"},
                 {15, "e7b8da39cc0411da07f6dfd311ff7e87"},  {16, "f96f8ff7e248e370cf3eacab4a798af2"},
                 {17, "3a3b6ecaea261126f455a6b7f81b0a07"},  {31, "8a8133d063f6eac77c6ba13c8452e84a"},
                 {32, "f511f72c4bd53fb439c0572dc2609b5c"},  {33, "1cf6f73c2be4fa3f4a2ff75e1fc9b7af"},
                 {999, "634efa5cd8085e08dccf1fc62dc49ddf"}, {1000, "1a1d2ff95dcfa21a294d17004999e589"}};
    for (size_t k = 0; k < sizeof known / sizeof known[0]; k++) {
        size_t n = known[k].len;
        char h[33];
        hash128_hex(buf, n, h);
        assert_string_equal(h, known[k].hex);
        size_t step = n > 40 ? 7 : 1;
        for (size_t a = 0; a <= n; a += step)
            for (size_t b = a; b <= n; b += step) {
                hash128_state s;
                hash128_begin(&s, n);
                hash128_add(&s, buf, a);
                hash128_add(&s, buf + a, b - a);
                hash128_add(&s, buf + b, n - b);
                hash128_end_hex(&s, h);
                assert_string_equal(h, known[k].hex);
            }
    }
}

/* Migration 019 on rows recorded before it: the category where the message's words tell it,
 * NULL where they do not.  The messages are those the import wrote before 019 (the same
 * words it writes now). */
static void test_import_error_category_backfill(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "backfill.db");
    unlink(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    /* Back to the table as 001 made it, with old rows. */
    assert_int_equal(sqlite3_exec(db, "DROP INDEX import_error_category; ALTER TABLE import_error DROP COLUMN category",
                                  NULL, NULL, NULL), SQLITE_OK);
    static const struct {
        const char *message, *category;
    } rows[] = {
        {"offset 120000: damaged, data lost: data holds 167 complete frames of the 338 declared; not imported "
         "(--accept-damaged imports what is complete)", "damaged"},
        {"offset 1100: file ends at byte 1100, before the first of 30 declared frames", "damaged"},
        {"offset 1: byte 2 is 0x78, not the C3D key 0x50", "format"},
        {"POINT:UNITS \"furlong\" is not a length unit pitchlab knows", "format"},
        {"line 4, column 3: not a number", "format"},
        {"metadata: Static01: the file name does not match the pattern", "metadata"},
        {"cannot open: No such file or directory", "io"},
        {"not a regular file", "io"},
        {"s.csv:5:1: pitcher \"P1\" measured on 2024-01-01 is already on line 2", "duplicate"},
        {"s.csv:2:2: 185 in height_m is outside 1-2.5 m: centimetres? use height_cm", NULL}, /* csv or metadata */
        {"storing trial: database or disk is full", NULL},
    };
    size_t n = sizeof rows / sizeof rows[0];
    for (size_t i = 0; i < n; i++) {
        sqlite3_stmt *st;
        assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO import_error(file, message, time) VALUES ('f', ?1, 't')",
                                            -1, &st, NULL), SQLITE_OK);
        sqlite3_bind_text(st, 1, rows[i].message, -1, SQLITE_STATIC);
        assert_int_equal(sqlite3_step(st), SQLITE_DONE);
        sqlite3_finalize(st);
    }
    const char *mig = db_query_text("schema/019_import_error_category.sql");
    assert_non_null(mig);
    assert_int_equal(sqlite3_exec(db, mig, NULL, NULL, NULL), SQLITE_OK);
    for (size_t i = 0; i < n; i++) {
        sqlite3_stmt *st;
        assert_int_equal(sqlite3_prepare_v2(db, "SELECT category FROM import_error WHERE id = ?1", -1, &st, NULL),
                         SQLITE_OK);
        sqlite3_bind_int64(st, 1, (long long)i + 1);
        assert_int_equal(sqlite3_step(st), SQLITE_ROW);
        const char *got = (const char *)sqlite3_column_text(st, 0);
        if (rows[i].category ? !got || strcmp(got, rows[i].category) != 0 : got != NULL)
            fail_msg("\"%s\": category %s, expected %s", rows[i].message, got ? got : "NULL",
                     rows[i].category ? rows[i].category : "NULL");
        sqlite3_finalize(st);
    }
    db_close(db);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_marks_and_migrates),
        cmocka_unit_test(test_bulk_checkpoint),
        cmocka_unit_test(test_refuses_foreign_files),
        cmocka_unit_test(test_params),
        cmocka_unit_test(test_error_table),
        cmocka_unit_test(test_hash),
        cmocka_unit_test(test_hash_pieces),
        cmocka_unit_test(test_import_error_category_backfill),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
