/* db_ckpt.h - a bulk write's WAL checkpoints on a thread of their own.
 *
 * The import, the kinematics and the dynamics stages write one transaction per trial through
 * one writer thread while workers compute the next trials.  SQLite's auto-checkpoint would
 * copy the WAL into the database file and sync both files on that writer thread, after its
 * commit, and the workers would stop with it once their window is full.  From db_ckpt_start
 * until db_ckpt_stop, a second connection to the same file runs the checkpoints on a thread
 * of its own whenever every_bytes more of the WAL are committed (DB_BULK_CHECKPOINT_BYTES for
 * every stage, base/db.h), so the writer goes on committing.  What is stored and how durable
 * it is are the same: the writer's connection keeps synchronous = NORMAL, the checkpointing
 * connection uses it too, and a passive checkpoint copies only committed frames and takes no
 * lock a writer needs.  The WAL is written from its start again about every 2 x every_bytes
 * (the writer copying the last few MiB itself: a stop of some 20-50 ms), and stays below
 * about 4 x every_bytes: past that the writer waits for the thread and copies the rest.
 *
 * A checkpoint that fails (a full disk, an I/O error, a damaged file; not SQLITE_BUSY, which
 * another process's checkpoint causes and the next commit retries) is kept, the first one,
 * and returned by db_ckpt_check and db_ckpt_stop: a stage checks after each stored unit and
 * stops, the units committed before it stay whole in the WAL. */
#ifndef PITCHLAB_DB_CKPT_H
#define PITCHLAB_DB_CKPT_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"

typedef struct db_ckpt db_ckpt;

typedef struct {
    size_t runs;     /* checkpoints run by the thread */
    size_t finished; /* the writer's copies of the rest that left the WAL wholly copied */
    size_t waits;    /* times the writer waited for the thread, the WAL at its limit */
} db_ckpt_stats;

/* Starts the checkpoints of db's bulk write into *out.  When no second connection or thread
 * can be had (an in-memory or temporary database, no memory for a connection), db
 * checkpoints itself every every_bytes instead (SQLite's auto-checkpoint), and *out still
 * stops it.  PL_ENOMEM, *out NULL and db unchanged only when not even that fits in memory. */
int db_ckpt_start(sqlite3 *db, size_t every_bytes, db_ckpt **out, pl_err *err) __attribute__((warn_unused_result));

/* PL_OK, or the first failed checkpoint as PL_EDB: "checkpointing the WAL of FILE: why".
 * Called on the writer's thread between its transactions; NULL is PL_OK. */
int db_ckpt_check(db_ckpt *ck, pl_err *err) __attribute__((warn_unused_result));

/* Waits for a checkpoint under way, closes the second connection, gives db SQLite's default
 * auto-checkpoint again and frees ck (NULL: nothing).  Returns db_ckpt_check's answer; stats
 * (may be NULL) receives the counts.  Call before db is closed. */
int db_ckpt_stop(db_ckpt *ck, db_ckpt_stats *stats, pl_err *err);

#endif
