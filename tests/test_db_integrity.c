/* test_db_integrity.c - db.c under damage, contention and read-only files: a page overwritten
 * (the damaged-file message with the page number, known here because the test chose the
 * page), a file cut short, a read snapshot held across BEGIN IMMEDIATE while another
 * connection commits (SQLITE_BUSY_SNAPSHOT), a file-size limit, and a read-only bind mount
 * (in a private mount namespace of this process; where the process may not mount, e.g.
 * without root, SQLite's mode=ro URI stands in, and the test says so). */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/db.h"
#include "base/err.h"
#include "testutil.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_db_integrity");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static void path_in_tmp(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", tmpdir, name); }

static long long query_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

/* A pitchlab database at path with a table `t` of 200 rows spread over many pages; closed,
 * so its WAL is checkpointed into the file. */
static void make_db(const char *path)
{
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_int_equal(db_exec(db, "CREATE TABLE t(id INTEGER PRIMARY KEY, v TEXT); "
                                 "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 200) "
                                 "INSERT INTO t SELECT i, printf('%.500c', 'x') FROM n;",
                             "filling", &err),
                     PL_OK);
    db_close(db);
}

static void overwrite_page(const char *path, long page, long page_size)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    assert_int_equal(fseek(f, (page - 1) * page_size, SEEK_SET), 0);
    for (long i = 0; i < page_size; i++)
        fputc((int)((i * 7919 + 13) & 0xff), f);
    assert_int_equal(fclose(f), 0);
}

static void test_damaged_page_is_named(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "page.db");
    make_db(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    long root = (long)query_int(db, "SELECT rootpage FROM sqlite_master WHERE name = 't'");
    long psize = (long)query_int(db, "PRAGMA page_size");
    db_close(db);
    overwrite_page(path, root, psize);
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK); /* the schema pages are intact */
    sqlite3_stmt *st;
    assert_int_equal(db_prepare(db, "SELECT count(*) FROM t", &st, &err), PL_OK);
    int r = sqlite3_step(st);
    assert_true(db_is_damage(sqlite3_extended_errcode(db)));
    assert_int_not_equal(r, SQLITE_ROW);
    sqlite3_finalize(st);
    assert_int_equal(db_fail(db, "counting", &err), PL_EDB);
    char want[64];
    snprintf(want, sizeof want, "is damaged (page %ld): run `pitchlab check`, restore a copy", root);
    assert_non_null(strstr(err.msg, want));
    assert_non_null(strstr(err.msg, "page.db"));
    assert_int_equal(db_quick_check(db, &err), PL_EDB);
    assert_non_null(strstr(err.msg, want));
    db_close(db);
}

static void test_cut_database_is_damaged(void **state)
{
    (void)state;
    char path[300], cut[300], text[300];
    path_in_tmp(path, sizeof path, "whole.db");
    path_in_tmp(cut, sizeof cut, "cut.db");
    path_in_tmp(text, sizeof text, "text.db");
    make_db(path);
    size_t n;
    char *b = tu_read_file(path, &n);
    assert_non_null(b);
    FILE *f = fopen(cut, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(b, 1, 60, f), 60);
    fclose(f);
    free(b);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(cut, 0, &db, &err), PL_EDB);
    assert_non_null(strstr(err.msg, "cut.db is damaged (cut to 60 bytes)"));
    f = fopen(text, "wb");
    assert_non_null(f);
    for (int i = 0; i < 300; i++)
        fputc('a' + i % 26, f);
    fclose(f);
    assert_int_equal(db_open(text, 0, &db, &err), PL_ENOTDB);
    assert_non_null(strstr(err.msg, "not an SQLite database"));
}

/* A statement still reading keeps its snapshot; once another connection commits, BEGIN
 * IMMEDIATE gets SQLITE_BUSY_SNAPSHOT, which db_begin names; after a reset it succeeds. */
static void test_busy_snapshot_is_named(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "snap.db");
    make_db(path);
    sqlite3 *a, *b;
    pl_err err;
    assert_int_equal(db_open(path, 0, &a, &err), PL_OK);
    assert_int_equal(db_open(path, 0, &b, &err), PL_OK);
    sqlite3_stmt *list;
    assert_int_equal(db_prepare(a, "SELECT id FROM t ORDER BY id", &list, &err), PL_OK);
    assert_int_equal(sqlite3_step(list), SQLITE_ROW);
    assert_int_equal(db_exec(b, "UPDATE t SET v = 'y' WHERE id = 7", "writing", &err), PL_OK);
    assert_int_equal(db_begin(a, &err), PL_EDB);
    assert_non_null(strstr(err.msg, "SQLITE_BUSY_SNAPSHOT"));
    assert_non_null(strstr(err.msg, "SELECT id FROM t ORDER BY id"));
    sqlite3_reset(list);
    assert_int_equal(db_begin(a, &err), PL_OK);
    assert_int_equal(db_exec(a, "UPDATE t SET v = 'z' WHERE id = 8", "writing", &err), PL_OK);
    assert_int_equal(db_commit(a, &err), PL_OK);
    sqlite3_finalize(list);
    db_close(a);
    db_close(b);
}

/* Past a file-size limit the write fails (SIGXFSZ ignored, as main does) and the message
 * names the limit. */
static void test_file_size_limit_is_named(void **state)
{
    (void)state;
    char path[300];
    path_in_tmp(path, sizeof path, "limit.db");
    make_db(path);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    lim.rlim_cur = (rlim_t)sb.st_size + 8192;
    lim.rlim_max = old.rlim_max;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    /* More than the database file holds (16 KiB pages: a few MB), so the WAL passes the limit. */
    int rc = db_exec(db, "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 20000) "
                         "INSERT INTO t(v) SELECT printf('%.900c', 'w') FROM n",
                     "filling", &err);
    setrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, prev);
    assert_int_equal(rc, PL_EDB);
    char want[96];
    snprintf(want, sizeof want, "the file-size limit (ulimit -f) is %llu bytes", (unsigned long long)lim.rlim_cur);
    assert_non_null(strstr(err.msg, want));
    db_close(db);
}

/* A read-only bind mount: DB_OPEN_READONLY reads (as an immutable file when the WAL index
 * cannot be made); a read-write open fails naming the file as read-only. */
static void test_read_only_mount(void **state)
{
    (void)state;
    char dir[300], mnt[300], path[320], mpath[340];
    path_in_tmp(dir, sizeof dir, "rodir");
    path_in_tmp(mnt, sizeof mnt, "romnt");
    assert_int_equal(mkdir(dir, 0777), 0);
    assert_int_equal(mkdir(mnt, 0777), 0);
    snprintf(path, sizeof path, "%s/ro.db", dir);
    snprintf(mpath, sizeof mpath, "%s/ro.db", mnt);
    make_db(path);
    /* In a mount namespace of this process alone, so nothing outlives the test.  Where this
     * process may not mount (no CAP_SYS_ADMIN), the same checks run on SQLite's mode=ro URI,
     * which refuses writes as a read-only file does, and the test says so. */
    int mounted = unshare(CLONE_NEWNS) == 0 && mount(NULL, "/", NULL, MS_REC | MS_PRIVATE, NULL) == 0 &&
                  mount(dir, mnt, NULL, MS_BIND, NULL) == 0;
    if (mounted && mount(NULL, mnt, NULL, MS_REMOUNT | MS_BIND | MS_RDONLY, NULL) != 0) {
        umount2(mnt, MNT_DETACH);
        mounted = 0;
    }
    if (!mounted) {
        fprintf(stderr, "note: no read-only bind mount here; checking file:%s?mode=ro instead\n", path);
        snprintf(mpath, sizeof mpath, "file:%s?mode=ro", path);
    }
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(mpath, DB_OPEN_READONLY, &db, &err), PL_OK);
    assert_int_equal(query_int(db, "SELECT count(*) FROM t"), 200);
    db_close(db);
    int rc = db_open(mpath, 0, &db, &err);
    if (rc == PL_OK) {
        /* Opening may succeed when nothing needs writing; the first write must fail. */
        rc = db_exec(db, "UPDATE t SET v = 'q' WHERE id = 1", "writing", &err);
        db_close(db);
    }
    assert_int_not_equal(rc, PL_OK);
    assert_non_null(strstr(err.msg, "ro.db"));
    assert_non_null(strstr(err.msg, "read-only"));
    if (mounted)
        umount2(mnt, MNT_DETACH);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_damaged_page_is_named),    cmocka_unit_test(test_cut_database_is_damaged),
        cmocka_unit_test(test_busy_snapshot_is_named),   cmocka_unit_test(test_file_size_limit_is_named),
        cmocka_unit_test(test_read_only_mount),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
