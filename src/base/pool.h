/* pool.h - one worker pool: jobs submitted in order, computed by N threads, results handed
 * back to one consumer in submission order (after htslib's thread_pool.h).
 *
 * A job is a function and its argument; it writes its result into memory the caller owns
 * (usually a ring of `window` slots indexed by seq % window) and returns a status, 0 for
 * success, that the pool hands back untouched.  One thread, the pool's owner, submits and
 * retrieves; the workers only run jobs.  At most `window` jobs (and, with a budget, jobs of
 * at most `budget` total cost) are submitted and not yet retrieved, which bounds the memory
 * their results take.  With threads <= 1 no thread is started: pool_submit runs the job at
 * once in the caller's thread, so a run is deterministic and needs no locking in the job.
 * No SQLite and no application header: leaf modules may use it too.  No global state. */
#ifndef PITCHLAB_POOL_H
#define PITCHLAB_POOL_H
#include <stddef.h>
#include <stdint.h>

typedef struct pool pool;

enum {
    POOL_OK = 0,
    POOL_ENOMEM,    /* out of memory opening the pool */
    POOL_ETHREAD,   /* not one worker thread could be started */
    POOL_EFULL,     /* pool_submit: no room (see pool_room); nothing was queued */
    POOL_EEMPTY     /* pool_next: no job is waiting to be retrieved */
};

/* Computes job seq (0, 1, 2 ... in submission order) on worker number `worker`
 * (0 .. pool_threads() - 1, one thread at a time per number, so a per-worker workspace needs
 * no lock).  Returns the job's status, 0 for success. */
typedef int (*pool_job_fn)(void *arg, size_t seq, size_t worker);

/* Opens a pool of `threads` workers (0 or 1: inline, no thread) that keeps at most `window`
 * jobs (0 means 2 x threads) and, when budget > 0, at most `budget` cost in flight; a job is
 * always admitted when nothing is in flight, whatever its cost.  Inline pools keep one job
 * in flight.  When fewer threads start than asked for the pool runs with those that did;
 * POOL_ETHREAD only when none did.  The caller closes the pool with pool_close. */
int pool_open(size_t threads, size_t window, uint64_t budget, pool **out) __attribute__((warn_unused_result));

/* The number of workers (1 for an inline pool): the bound on the `worker` argument. */
size_t pool_threads(const pool *p);

/* Can a job of this cost be submitted now (1), or must the owner retrieve one first (0)? */
int pool_room(const pool *p, uint64_t cost);

/* Jobs submitted and not yet retrieved. */
size_t pool_pending(const pool *p);

/* Submits job fn(arg, seq, worker) of the given cost; *seq (may be NULL) gets its number.
 * POOL_EFULL, queuing nothing, when pool_room says no.  An inline pool runs the job here. */
int pool_submit(pool *p, pool_job_fn fn, void *arg, uint64_t cost, size_t *seq) __attribute__((warn_unused_result));

/* Waits for the oldest job not yet retrieved and gives its number and the status its
 * function returned; its cost leaves the budget.  POOL_EEMPTY when nothing is pending. */
int pool_next(pool *p, size_t *seq, int *status) __attribute__((warn_unused_result));

/* Runs fn for seq = 0 .. n - 1 on the pool (which must have nothing pending) and waits for
 * them.  Returns 0, or the status of the first job in submission order that failed, *failed
 * (may be NULL) its seq; after a failure no further job is submitted, those already
 * submitted finish.  Every job's result is in the caller's memory when it returns. */
int pool_for(pool *p, size_t n, pool_job_fn fn, void *arg, size_t *failed);

/* Stops the pool: jobs not yet started are dropped (their results never written), running
 * ones finish, the threads are joined and everything is freed.  Accepts NULL.  Results of
 * jobs that were not retrieved are the caller's to free. */
void pool_close(pool *p);

/* A message for a pool status; never NULL. */
const char *pool_strerror(int code);

#endif
