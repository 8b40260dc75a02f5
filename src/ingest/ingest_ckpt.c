/* ingest_ckpt.c - the import's WAL checkpoints on a thread of their own (ingest_int.h).
 *
 * A checkpoint copies the WAL's pages into the database file and syncs both files.  Run by
 * the writer itself (SQLite's auto-checkpoint after a commit), those syncs stop the one
 * thread every trial passes through for most of a second per 64 MiB on this machine, and
 * the workers then stop too, their window full.  Here a second connection runs passive
 * checkpoints on its own thread while the writer goes on committing: a passive checkpoint
 * takes no lock a writer needs and copies only committed frames, so what is stored, and the
 * guarantee that a killed import leaves whole trials, are the same.
 *
 * The WAL is written from its start again only once every frame in it is in the database
 * file (SQLite restarts it at the next write transaction).  The thread copies what was
 * committed when it started, and the writer commits more meanwhile; so when a checkpoint
 * leaves little behind (`small` frames), the writer copies that rest itself after its next
 * commit (a few MiB: a short stop), and the WAL starts over.  If the thread falls behind,
 * the writer waits for it once the WAL holds `limit` frames and then copies the rest itself:
 * the WAL never holds much more than `limit` frames. */
#include <pthread.h>
#include <stdlib.h>

#include "base/db.h"
#include "ingest/ingest_int.h"

struct ingest_ckpt {
    sqlite3 *db;          /* the writer's connection */
    sqlite3 *own;         /* the checkpointing thread's */
    pthread_t tid;
    pthread_mutex_t mu;
    pthread_cond_t cv;    /* a checkpoint asked for, stop, or a checkpoint finished */
    int run, busy, stop;
    int every, small, limit; /* frames: start a checkpoint, copy the rest, wait */
    int done;             /* frames of this WAL the last checkpoint left copied */
    size_t runs, finished; /* checkpoints by the thread; the writer's own final copies */
};

static void *ckpt_main(void *arg)
{
    ingest_ckpt *ck = arg;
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
        ck->runs++;
        ck->busy = 0;
        pthread_cond_broadcast(&ck->cv);
    }
    pthread_mutex_unlock(&ck->mu);
    return NULL;
}

/* The writer's WAL hook, after each commit; frames = the frames now in the WAL. */
static int ckpt_hook(void *arg, sqlite3 *db, const char *name, int frames)
{
    ingest_ckpt *ck = arg;
    pthread_mutex_lock(&ck->mu);
    while (ck->busy && frames >= ck->limit)
        pthread_cond_wait(&ck->cv, &ck->mu);
    int copy_rest = 0;
    if (!ck->busy) {
        /* Fewer frames than were copied: the WAL was written from its start again since. */
        int base = frames >= ck->done ? ck->done : 0;
        int pending = frames - base;
        if (frames >= ck->limit) {
            copy_rest = 1; /* the thread does not catch up: the writer finishes the copy */
        } else if (pending >= ck->every || (base > 0 && pending > ck->small)) {
            ck->busy = 1;
            ck->run = 1;
            pthread_cond_broadcast(&ck->cv);
        } else if (base > 0) {
            copy_rest = 1;
        }
    }
    pthread_mutex_unlock(&ck->mu);
    if (copy_rest) {
        int log = -1, done = -1;
        if (sqlite3_wal_checkpoint_v2(db, name, SQLITE_CHECKPOINT_PASSIVE, &log, &done) == SQLITE_OK && done == log) {
            pthread_mutex_lock(&ck->mu);
            ck->done = 0; /* all copied: the next transaction starts the WAL over */
            ck->finished++;
            pthread_mutex_unlock(&ck->mu);
        }
    }
    return SQLITE_OK;
}

ingest_ckpt *ingest_ckpt_start(sqlite3 *db, size_t every_bytes)
{
    const char *path = sqlite3_db_filename(db, "main");
    int page = 0;
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &st, NULL) == SQLITE_OK) {
        page = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int(st, 0) : 0;
        sqlite3_finalize(st);
    }
    ingest_ckpt *ck = path && *path && page > 0 ? calloc(1, sizeof *ck) : NULL;
    if (!ck)
        goto fallback;
    ck->db = db;
    ck->every = (int)(every_bytes / (size_t)page) > 1 ? (int)(every_bytes / (size_t)page) : 2;
    ck->small = ck->every / 16 > 1 ? ck->every / 16 : 1;
    ck->limit = 4 * ck->every;
    /* The same durability as the writer's connection (db.c: synchronous NORMAL), and one read
     * so that the connection has the WAL open before its first checkpoint. */
    if (sqlite3_open_v2(path, &ck->own, SQLITE_OPEN_READWRITE, NULL) != SQLITE_OK ||
        sqlite3_exec(ck->own, "PRAGMA synchronous = NORMAL; SELECT count(*) FROM sqlite_master", NULL, NULL, NULL) !=
            SQLITE_OK) {
        sqlite3_close_v2(ck->own);
        free(ck);
        goto fallback;
    }
    sqlite3_busy_timeout(ck->own, 60000); /* as db.c gives every connection */
    pthread_mutex_init(&ck->mu, NULL);
    pthread_cond_init(&ck->cv, NULL);
    if (pthread_create(&ck->tid, NULL, ckpt_main, ck) != 0) {
        pthread_cond_destroy(&ck->cv);
        pthread_mutex_destroy(&ck->mu);
        sqlite3_close_v2(ck->own);
        free(ck);
        goto fallback;
    }
    /* Replaces the auto-checkpoint (the same hook slot) for the writer's connection. */
    sqlite3_wal_hook(db, ckpt_hook, ck);
    return ck;
fallback:
    /* No second connection or thread: the writer checkpoints itself, as db.h describes. */
    db_bulk_writes(db, 1);
    return NULL;
}

void ingest_ckpt_stop(ingest_ckpt *ck, size_t *runs, size_t *finished)
{
    if (runs)
        *runs = ck ? ck->runs : 0;
    if (finished)
        *finished = ck ? ck->finished : 0;
    if (!ck)
        return;
    sqlite3_wal_hook(ck->db, NULL, NULL);
    pthread_mutex_lock(&ck->mu);
    ck->stop = 1;
    pthread_cond_broadcast(&ck->cv);
    pthread_mutex_unlock(&ck->mu);
    pthread_join(ck->tid, NULL);
    if (runs)
        *runs = ck->runs;
    if (finished)
        *finished = ck->finished;
    sqlite3_close_v2(ck->own);
    pthread_cond_destroy(&ck->cv);
    pthread_mutex_destroy(&ck->mu);
    free(ck);
}
