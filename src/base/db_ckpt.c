/* db_ckpt.c - a bulk write's WAL checkpoints on a thread of their own (db_ckpt.h).
 *
 * A checkpoint copies the WAL's pages into the database file and syncs both files.  Run by
 * the writer itself (SQLite's auto-checkpoint after a commit), those syncs stop the one
 * thread every trial passes through for most of a second per 64 MiB on this machine, and
 * the workers then stop too, their window full.  Here a second connection runs passive
 * checkpoints on its own thread while the writer goes on committing: a passive checkpoint
 * takes no lock a writer needs and copies only committed frames, so what is stored, and the
 * guarantee that a killed stage leaves whole trials, are the same.
 *
 * The WAL is written from its start again only once every frame in it is in the database
 * file (SQLite restarts it at the next write transaction).  The thread copies what was
 * committed when it started, and the writer commits more meanwhile; so once the WAL holds
 * `restart` frames and a checkpoint leaves little behind (`small` frames), the writer copies
 * that rest itself after its next commit (a few MiB, but two syncs: a stop of 20-50 ms),
 * and the WAL starts over.  `restart` is twice the interval, so that the writer stops once
 * per 128 MiB rather than per 64: measured on the full cohort, its syncs took 0.24 s instead
 * of 0.57 in the kinematics and 1.3 s instead of 2.1 in the dynamics, for a WAL file of
 * about 140 MB instead of 75 during the stage.  If the thread falls behind, the writer waits
 * for it once the WAL holds `limit` frames and then copies the rest itself: the WAL never
 * holds much more than `limit` frames. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

#include "base/db.h"
#include "base/db_ckpt.h"

struct db_ckpt {
    sqlite3 *db;          /* the writer's connection */
    sqlite3 *own;         /* the checkpointing thread's; NULL: db checkpoints itself */
    pthread_t tid;
    pthread_mutex_t mu;
    pthread_cond_t cv;    /* a checkpoint asked for, stop, or a checkpoint finished */
    int run, busy, stop;
    int every, small, restart, limit; /* frames: start a checkpoint, copy the rest, start over, wait */
    int done;             /* frames of this WAL the last checkpoint left copied */
    db_ckpt_stats stats;
    int fail;             /* the first failed checkpoint's SQLite code, 0 when none */
    char why[900];        /* its text; empty for a damaged file (db_ckpt_check asks then) */
};

/* Is rc a checkpoint's failure to report?  SQLITE_BUSY only says that another connection
 * (another pitchlab, the sqlite3 shell) was checkpointing the same file just then. */
static int is_failure(int rc)
{
    return rc != SQLITE_OK && (rc & 0xff) != SQLITE_BUSY;
}

/* Keeps the first failure, from connection c, the caller holding ck->mu.  A damaged file's
 * text names the damaged page, which db_error_text finds with a query: that query is left
 * to db_ckpt_check, on the writer's thread and outside its commit. */
static void note_failure(db_ckpt *ck, sqlite3 *c, int rc)
{
    if (ck->fail)
        return;
    ck->fail = rc;
    ck->why[0] = 0;
    if (!db_is_damage(rc))
        db_error_text(c, rc, ck->why, sizeof ck->why);
}

static void *ckpt_main(void *arg)
{
    db_ckpt *ck = arg;
    pthread_mutex_lock(&ck->mu);
    for (;;) {
        while (!ck->run && !ck->stop)
            pthread_cond_wait(&ck->cv, &ck->mu);
        if (ck->stop)
            break;
        ck->run = 0;
        pthread_mutex_unlock(&ck->mu);
        int log = -1, done = -1;
        int rc = sqlite3_wal_checkpoint_v2(ck->own, "main", SQLITE_CHECKPOINT_PASSIVE, &log, &done);
        pthread_mutex_lock(&ck->mu);
        /* A failed or busy checkpoint leaves the count as it was: the next commit asks again. */
        if (rc == SQLITE_OK && done >= 0)
            ck->done = done;
        else if (is_failure(rc))
            note_failure(ck, ck->own, rc);
        ck->stats.runs++;
        ck->busy = 0;
        pthread_cond_broadcast(&ck->cv);
    }
    pthread_mutex_unlock(&ck->mu);
    return NULL;
}

/* The writer's WAL hook, after each commit; frames = the frames now in the WAL. */
static int ckpt_hook(void *arg, sqlite3 *db, const char *name, int frames)
{
    db_ckpt *ck = arg;
    pthread_mutex_lock(&ck->mu);
    if (ck->busy && frames >= ck->limit)
        ck->stats.waits++;
    while (ck->busy && frames >= ck->limit)
        pthread_cond_wait(&ck->cv, &ck->mu);
    int copy_rest = 0;
    if (!ck->busy) {
        /* Fewer frames than were copied: the WAL was written from its start again since. */
        int base = frames >= ck->done ? ck->done : 0;
        int pending = frames - base;
        if (frames >= ck->limit) {
            copy_rest = 1; /* the thread does not catch up: the writer finishes the copy */
        } else if (pending >= ck->every || (frames >= ck->restart && base > 0 && pending > ck->small)) {
            ck->busy = 1;
            ck->run = 1;
            pthread_cond_broadcast(&ck->cv);
        } else if (frames >= ck->restart && base > 0) {
            copy_rest = 1;
        }
    }
    pthread_mutex_unlock(&ck->mu);
    if (copy_rest) {
        int log = -1, done = -1;
        int rc = sqlite3_wal_checkpoint_v2(db, name, SQLITE_CHECKPOINT_PASSIVE, &log, &done);
        pthread_mutex_lock(&ck->mu);
        if (rc == SQLITE_OK && done == log) {
            ck->done = 0; /* all copied: the next transaction starts the WAL over */
            ck->stats.finished++;
        } else if (is_failure(rc)) {
            note_failure(ck, db, rc);
        }
        pthread_mutex_unlock(&ck->mu);
    }
    /* The commit has happened whatever the checkpoint did: its failure is db_ckpt_check's
     * to report, not the committing statement's. */
    return SQLITE_OK;
}

static int page_size(sqlite3 *db)
{
    int page = 0;
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &st, NULL) == SQLITE_OK) {
        page = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int(st, 0) : 0;
        sqlite3_finalize(st);
    }
    return page;
}

/* The second connection and its thread; 0 when they are running. */
static int start_thread(db_ckpt *ck)
{
    const char *path = sqlite3_db_filename(ck->db, "main");
    if (!path || !*path)
        return -1;
    /* The same durability as the writer's connection (db.c: synchronous NORMAL), and one read
     * so that the connection has the WAL open before its first checkpoint. */
    if (sqlite3_open_v2(path, &ck->own, SQLITE_OPEN_READWRITE, NULL) != SQLITE_OK ||
        sqlite3_exec(ck->own, "PRAGMA synchronous = NORMAL; SELECT count(*) FROM sqlite_master", NULL, NULL, NULL) !=
            SQLITE_OK) {
        sqlite3_close_v2(ck->own);
        ck->own = NULL;
        return -1;
    }
    sqlite3_busy_timeout(ck->own, 60000); /* as db.c gives every connection */
    if (pthread_mutex_init(&ck->mu, NULL) != 0) {
        sqlite3_close_v2(ck->own);
        ck->own = NULL;
        return -1;
    }
    if (pthread_cond_init(&ck->cv, NULL) != 0) {
        pthread_mutex_destroy(&ck->mu);
        sqlite3_close_v2(ck->own);
        ck->own = NULL;
        return -1;
    }
    if (pthread_create(&ck->tid, NULL, ckpt_main, ck) != 0) {
        pthread_cond_destroy(&ck->cv);
        pthread_mutex_destroy(&ck->mu);
        sqlite3_close_v2(ck->own);
        ck->own = NULL;
        return -1;
    }
    return 0;
}

int db_ckpt_start(sqlite3 *db, size_t every_bytes, db_ckpt **out, pl_err *err)
{
    *out = NULL;
    db_ckpt *ck = calloc(1, sizeof *ck);
    if (!ck)
        return pl_fail(err, PL_ENOMEM, "out of memory for the WAL's checkpoints");
    ck->db = db;
    int page = page_size(db);
    size_t pages = every_bytes / (size_t)(page > 0 ? page : 16384);
    ck->every = pages > 1 ? (pages < 1 << 24 ? (int)pages : 1 << 24) : 2;
    ck->small = ck->every / 16 > 1 ? ck->every / 16 : 1;
    ck->limit = 4 * ck->every;
    ck->restart = 2 * ck->every;
    if (page > 0 && start_thread(ck) == 0)
        sqlite3_wal_hook(db, ckpt_hook, ck); /* replaces the auto-checkpoint (the same slot) */
    else
        sqlite3_wal_autocheckpoint(db, ck->every); /* the writer checkpoints itself */
    *out = ck;
    return PL_OK;
}

int db_ckpt_check(db_ckpt *ck, pl_err *err)
{
    if (!ck || !ck->own)
        return PL_OK;
    pthread_mutex_lock(&ck->mu);
    int fail = ck->fail;
    char why[sizeof ck->why];
    snprintf(why, sizeof why, "%s", ck->why);
    pthread_mutex_unlock(&ck->mu);
    if (!fail)
        return PL_OK;
    if (!why[0])
        db_error_text(ck->db, fail, why, sizeof why);
    const char *file = sqlite3_db_filename(ck->db, "main");
    return pl_fail(err, PL_EDB, "checkpointing the WAL of %s: %s", file && *file ? file : "the database", why);
}

int db_ckpt_stop(db_ckpt *ck, db_ckpt_stats *stats, pl_err *err)
{
    if (stats)
        *stats = (db_ckpt_stats){0, 0, 0};
    if (!ck)
        return PL_OK;
    int rc = PL_OK;
    if (ck->own) {
        sqlite3_wal_hook(ck->db, NULL, NULL);
        pthread_mutex_lock(&ck->mu);
        ck->stop = 1;
        pthread_cond_broadcast(&ck->cv);
        pthread_mutex_unlock(&ck->mu);
        pthread_join(ck->tid, NULL);
        rc = db_ckpt_check(ck, err);
        sqlite3_close_v2(ck->own);
        pthread_cond_destroy(&ck->cv);
        pthread_mutex_destroy(&ck->mu);
    }
    if (stats)
        *stats = ck->stats;
    db_bulk_writes(ck->db, 0); /* SQLite's default auto-checkpoint, 1,000 pages */
    free(ck);
    return rc;
}
