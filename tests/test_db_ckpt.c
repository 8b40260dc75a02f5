/* test_db_ckpt.c - a bulk write's WAL checkpoints on a thread of their own (base/db_ckpt.c):
 * the WAL bounded and started over, what was written read back whole, a failed checkpoint
 * reported (not lost) with the stage's commits kept, and the fallback to SQLite's own
 * auto-checkpoint where no second connection can be had. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/db.h"
#include "base/db_ckpt.h"
#include "base/err.h"
#include "testutil.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_db_ckpt");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static void tmp_path(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", tmpdir, name); }

static long long q_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

enum { LEN = 15 * 1024, EVERY = 16 };

/* Row i's bytes, different for every row and offset. */
static void fill(unsigned char *buf, int i)
{
    for (int k = 0; k < LEN; k++)
        buf[k] = (unsigned char)(i * 31 + k * 7);
}

/* A new pitchlab database at name with table ck, the schema's pages out of the WAL, so that
 * the WAL's size measures the rows alone; *wal receives the WAL's path. */
static sqlite3 *fresh(const char *name, char *path, size_t n, char *wal, size_t nw)
{
    tmp_path(path, n, name);
    snprintf(wal, nw, "%s-wal", path);
    unlink(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_int_equal(sqlite3_exec(db, "CREATE TABLE ck(id INTEGER PRIMARY KEY, x BLOB)", NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_wal_checkpoint_v2(db, NULL, SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL), SQLITE_OK);
    return db;
}

/* Rows 0 .. rows - 1 of ck are there, each as written, and the file is sound. */
static void rows_read_back(sqlite3 *db, int rows)
{
    unsigned char *buf = malloc(LEN);
    assert_non_null(buf);
    sqlite3_stmt *sel;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT id, x FROM ck ORDER BY id", -1, &sel, NULL), SQLITE_OK);
    int n = 0;
    while (sqlite3_step(sel) == SQLITE_ROW) {
        int i = sqlite3_column_int(sel, 0);
        assert_int_equal(i, n);
        fill(buf, i);
        assert_int_equal(sqlite3_column_bytes(sel, 1), LEN);
        assert_memory_equal(sqlite3_column_blob(sel, 1), buf, LEN);
        n++;
    }
    sqlite3_finalize(sel);
    free(buf);
    assert_int_equal(n, rows);
    assert_int_equal(q_int(db, "SELECT count(*) FROM pragma_integrity_check WHERE integrity_check <> 'ok'"), 0);
}

/* 3,000 transactions of one 15 KiB row each, with a checkpoint asked for every 16 pages: the
 * thread checkpoints, the WAL is wholly copied and written from its start again once it
 * holds twice the interval (it then holds at least those 32 pages, and never more than the
 * 64 of 4 x the interval, plus one transaction), and every row reads back as written, before
 * and after the connection is closed. */
static void test_checkpoint_thread(void **state)
{
    (void)state;
    char path[400], wal[420];
    sqlite3 *db = fresh("ckpt.db", path, sizeof path, wal, sizeof wal);
    const long long page = q_int(db, "PRAGMA page_size");
    enum { ROWS = 3000 };
    db_ckpt *ck = NULL;
    pl_err err;
    assert_int_equal(db_ckpt_start(db, (size_t)(EVERY * page), &ck, &err), PL_OK);
    assert_non_null(ck);
    unsigned char *buf = malloc(LEN);
    assert_non_null(buf);
    sqlite3_stmt *ins;
    assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO ck(id, x) VALUES (?1, ?2)", -1, &ins, NULL), SQLITE_OK);
    long long most = 0;
    for (int i = 0; i < ROWS; i++) {
        fill(buf, i);
        sqlite3_bind_int(ins, 1, i);
        sqlite3_bind_blob(ins, 2, buf, LEN, SQLITE_STATIC);
        assert_int_equal(sqlite3_step(ins), SQLITE_DONE);
        sqlite3_reset(ins);
        assert_int_equal(db_ckpt_check(ck, &err), PL_OK);
        struct stat sb;
        if (stat(wal, &sb) == 0 && sb.st_size > most)
            most = sb.st_size;
    }
    sqlite3_finalize(ins);
    free(buf);
    db_ckpt_stats cs;
    assert_int_equal(db_ckpt_stop(ck, &cs, &err), PL_OK);
    assert_true(cs.runs > 0);
    assert_true(cs.finished > 0);
    /* Stopped, the connection has SQLite's default auto-checkpoint again. */
    assert_int_equal(q_int(db, "PRAGMA wal_autocheckpoint"), 1000);
    /* The WAL file keeps its largest size: 32 header bytes, 24 per frame besides the page. */
    assert_true(most >= 32 + 2 * EVERY * (page + 24));
    assert_true(most <= 32 + (4 * EVERY + 4) * (page + 24));
    assert_true(most < (long long)ROWS * LEN / 10);
    rows_read_back(db, ROWS);
    db_close(db);
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    rows_read_back(db, ROWS);
    db_close(db);
}

/* The database file may not grow by more than 2 MiB (ulimit -f; SIGXFSZ ignored, as main
 * does), while the WAL, bounded near 1.1 MiB, may: a checkpoint that copies the WAL's pages
 * into the file fails.  db_ckpt_check reports it, naming the checkpoint, the file and the limit,
 * before any commit has failed (the writer waits for the thread at 64 frames, 1 MiB, so the
 * failure is known by then); db_ckpt_stop reports it too; and every row committed before
 * is there, whole, once the limit is lifted. */
static void test_checkpoint_failure_reported(void **state)
{
    (void)state;
    char path[400], wal[420];
    sqlite3 *db = fresh("full.db", path, sizeof path, wal, sizeof wal);
    const long long page = q_int(db, "PRAGMA page_size");
    enum { ROWS = 3000, ROOM = 2 << 20 };
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    const long long limit = (long long)sb.st_size + ROOM;
    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    db_ckpt *ck = NULL;
    pl_err err;
    assert_int_equal(db_ckpt_start(db, (size_t)(EVERY * page), &ck, &err), PL_OK);
    unsigned char *buf = malloc(LEN);
    assert_non_null(buf);
    sqlite3_stmt *ins;
    assert_int_equal(sqlite3_prepare_v2(db, "INSERT INTO ck(id, x) VALUES (?1, ?2)", -1, &ins, NULL), SQLITE_OK);
    lim.rlim_cur = (rlim_t)limit;
    lim.rlim_max = old.rlim_max;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    int committed = 0, reported = 0, step = SQLITE_DONE;
    for (int i = 0; i < ROWS; i++) {
        fill(buf, i);
        sqlite3_bind_int(ins, 1, i);
        sqlite3_bind_blob(ins, 2, buf, LEN, SQLITE_STATIC);
        step = sqlite3_step(ins);
        sqlite3_reset(ins);
        if (step != SQLITE_DONE)
            break;
        committed++;
        if ((reported = db_ckpt_check(ck, &err)) != PL_OK)
            break;
    }
    sqlite3_finalize(ins);
    free(buf);
    pl_err serr;
    int src = db_ckpt_stop(ck, NULL, &serr);
    setrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, prev);
    assert_int_equal(step, SQLITE_DONE);
    assert_int_equal(reported, PL_EDB);
    /* It took more than half of 2 MiB's rows to fill them, and far fewer than all. */
    assert_true(committed > (int)(ROOM / LEN) / 2);
    assert_true(committed < ROWS);
    char want[480];
    snprintf(want, sizeof want, "checkpointing the WAL of %s: ", path);
    assert_non_null(strstr(err.msg, want));
    snprintf(want, sizeof want, "the file-size limit (ulimit -f) is %lld bytes", limit);
    assert_non_null(strstr(err.msg, want));
    assert_int_equal(src, PL_EDB);
    assert_string_equal(serr.msg, err.msg);
    rows_read_back(db, committed);
    db_close(db);
    assert_int_equal(db_open(path, 0, &db, &err), PL_OK);
    rows_read_back(db, committed);
    db_close(db);
}

/* A temporary database (no file a second connection could open): db checkpoints itself
 * every every_bytes, as SQLite's auto-checkpoint, and stopping gives back the default. */
static void test_checkpoint_fallback(void **state)
{
    (void)state;
    sqlite3 *db;
    assert_int_equal(sqlite3_open("", &db), SQLITE_OK);
    assert_int_equal(sqlite3_exec(db, "PRAGMA page_size = 4096; CREATE TABLE t(x)", NULL, NULL, NULL), SQLITE_OK);
    db_ckpt *ck = NULL;
    pl_err err;
    assert_int_equal(db_ckpt_start(db, DB_BULK_CHECKPOINT_BYTES, &ck, &err), PL_OK);
    assert_non_null(ck);
    assert_int_equal(q_int(db, "PRAGMA wal_autocheckpoint"), DB_BULK_CHECKPOINT_BYTES / 4096);
    assert_int_equal(sqlite3_exec(db, "INSERT INTO t VALUES (1)", NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(db_ckpt_check(ck, &err), PL_OK);
    db_ckpt_stats cs = {9, 9, 9};
    assert_int_equal(db_ckpt_stop(ck, &cs, &err), PL_OK);
    assert_int_equal(cs.runs + cs.finished + cs.waits, 0);
    assert_int_equal(q_int(db, "PRAGMA wal_autocheckpoint"), 1000);
    /* Nothing started is nothing to stop. */
    assert_int_equal(db_ckpt_check(NULL, &err), PL_OK);
    assert_int_equal(db_ckpt_stop(NULL, &cs, &err), PL_OK);
    sqlite3_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_checkpoint_thread),
        cmocka_unit_test(test_checkpoint_failure_reported),
        cmocka_unit_test(test_checkpoint_fallback),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
