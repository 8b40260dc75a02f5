/* pool.c - the worker pool of pool.h.
 *
 * The jobs in flight live in a ring of `window` entries: entry seq % window holds job seq
 * from its submission until the owner retrieves it.  Three counters run over the sequence
 * numbers, head <= start <= tail: head is the oldest job not retrieved, start the next job a
 * worker takes, tail the next number to give out.  Only the owner moves head and tail, only
 * workers move start, all under the one mutex; the cost in flight is the owner's alone. */
#include <pthread.h>
#include <stdlib.h>

#include "base/pool.h"

enum { ENTRY_QUEUED = 1, ENTRY_DONE = 2 };

typedef struct entry {
    pool_job_fn fn;
    void *arg;
    uint64_t cost;
    int state;
    int status;
} entry;

typedef struct pool_worker {
    pool *p;
    size_t index;
    pthread_t tid;
} pool_worker;

struct pool {
    entry *ring;
    size_t window;
    uint64_t budget, inflight;
    size_t head, start, tail;
    int stop;
    size_t nthreads;         /* threads running (0: inline) */
    pool_worker *workers;
    pthread_mutex_t mu;
    pthread_cond_t work;     /* a job was queued, or stop */
    pthread_cond_t done;     /* a job finished */
};

static void *worker_main(void *arg)
{
    pool_worker *w = arg;
    pool *p = w->p;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->stop && p->start == p->tail)
            pthread_cond_wait(&p->work, &p->mu);
        if (p->stop)
            break;
        size_t seq = p->start++;
        entry *e = &p->ring[seq % p->window];
        pool_job_fn fn = e->fn;
        void *jarg = e->arg;
        pthread_mutex_unlock(&p->mu);
        int status = fn(jarg, seq, w->index);
        pthread_mutex_lock(&p->mu);
        e->status = status;
        e->state = ENTRY_DONE;
        pthread_cond_broadcast(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

int pool_open(size_t threads, size_t window, uint64_t budget, pool **out)
{
    *out = NULL;
    pool *p = calloc(1, sizeof *p);
    if (!p)
        return POOL_ENOMEM;
    p->budget = budget;
    if (threads <= 1)
        p->window = 1;
    else
        p->window = window ? window : 2 * threads;
    p->ring = calloc(p->window, sizeof *p->ring);
    if (!p->ring) {
        free(p);
        return POOL_ENOMEM;
    }
    if (threads <= 1) {
        *out = p;
        return POOL_OK;
    }
    p->workers = calloc(threads, sizeof *p->workers);
    if (!p->workers) {
        free(p->ring);
        free(p);
        return POOL_ENOMEM;
    }
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->work, NULL);
    pthread_cond_init(&p->done, NULL);
    for (size_t k = 0; k < threads; k++) {
        p->workers[k].p = p;
        p->workers[k].index = k;
        if (pthread_create(&p->workers[k].tid, NULL, worker_main, &p->workers[k]) != 0)
            break;
        p->nthreads++;
    }
    if (p->nthreads == 0) {
        pool_close(p);
        return POOL_ETHREAD;
    }
    *out = p;
    return POOL_OK;
}

size_t pool_threads(const pool *p)
{
    return p->nthreads ? p->nthreads : 1;
}

size_t pool_pending(const pool *p)
{
    return p->tail - p->head;
}

int pool_room(const pool *p, uint64_t cost)
{
    if (p->tail - p->head >= p->window)
        return 0;
    return p->budget == 0 || p->inflight == 0 || (p->inflight <= p->budget && cost <= p->budget - p->inflight);
}

int pool_submit(pool *p, pool_job_fn fn, void *arg, uint64_t cost, size_t *seq)
{
    if (!pool_room(p, cost))
        return POOL_EFULL;
    size_t s = p->tail;
    entry *e = &p->ring[s % p->window];
    p->inflight += cost;
    if (seq)
        *seq = s;
    if (!p->nthreads) {
        e->cost = cost;
        e->status = fn(arg, s, 0);
        e->state = ENTRY_DONE;
        p->tail = s + 1;
        return POOL_OK;
    }
    pthread_mutex_lock(&p->mu);
    e->fn = fn;
    e->arg = arg;
    e->cost = cost;
    e->state = ENTRY_QUEUED;
    p->tail = s + 1;
    pthread_cond_signal(&p->work);
    pthread_mutex_unlock(&p->mu);
    return POOL_OK;
}

int pool_next(pool *p, size_t *seq, int *status)
{
    if (p->head == p->tail)
        return POOL_EEMPTY;
    entry *e = &p->ring[p->head % p->window];
    if (p->nthreads) {
        pthread_mutex_lock(&p->mu);
        while (e->state != ENTRY_DONE)
            pthread_cond_wait(&p->done, &p->mu);
        pthread_mutex_unlock(&p->mu);
    }
    if (seq)
        *seq = p->head;
    if (status)
        *status = e->status;
    p->inflight -= e->cost;
    e->state = 0;
    if (p->nthreads) {
        pthread_mutex_lock(&p->mu);
        p->head++;
        pthread_mutex_unlock(&p->mu);
    } else {
        p->head++;
    }
    return POOL_OK;
}

/* pool_for numbers its jobs from 0 whatever the pool ran before. */
typedef struct for_arg {
    pool_job_fn fn;
    void *arg;
    size_t base;
} for_arg;

static int for_job(void *arg, size_t seq, size_t worker)
{
    const for_arg *f = arg;
    return f->fn(f->arg, seq - f->base, worker);
}

int pool_for(pool *p, size_t n, pool_job_fn fn, void *arg, size_t *failed)
{
    for_arg f = {fn, arg, p->tail};
    size_t next = 0, seq = 0;
    int first = 0;
    for (;;) {
        while (!first && next < n && pool_room(p, 0)) {
            if (pool_submit(p, for_job, &f, 0, NULL) != POOL_OK)
                break;
            next++;
        }
        int status;
        if (pool_next(p, &seq, &status) != POOL_OK)
            break;
        if (status && !first) {
            first = status;
            if (failed)
                *failed = seq - f.base;
        }
    }
    return first;
}

void pool_close(pool *p)
{
    if (!p)
        return;
    if (p->workers) {
        pthread_mutex_lock(&p->mu);
        p->stop = 1;
        pthread_cond_broadcast(&p->work);
        pthread_mutex_unlock(&p->mu);
        for (size_t k = 0; k < p->nthreads; k++)
            pthread_join(p->workers[k].tid, NULL);
        pthread_mutex_destroy(&p->mu);
        pthread_cond_destroy(&p->work);
        pthread_cond_destroy(&p->done);
        free(p->workers);
    }
    free(p->ring);
    free(p);
}

const char *pool_strerror(int code)
{
    switch (code) {
    case POOL_OK:
        return "success";
    case POOL_ENOMEM:
        return "out of memory for the worker pool";
    case POOL_ETHREAD:
        return "no worker thread could be started";
    case POOL_EFULL:
        return "the worker pool has no room for another job";
    case POOL_EEMPTY:
        return "the worker pool has no job pending";
    default:
        return "unknown worker pool status";
    }
}
