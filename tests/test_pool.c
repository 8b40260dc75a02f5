/* test_pool.c - the worker pool (src/base/pool.h).
 *
 * The expected values are the submission order itself and sums in closed form: a job writes
 * a value computed from its number, and the consumer checks it gets numbers 0, 1, 2 ... with
 * their own values whatever the jobs' durations.  Bounds are watched from inside the jobs
 * with atomic counters, independently of the pool's own bookkeeping. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "base/pool.h"

#define MAXW 8

typedef struct ctx {
    double *out;            /* out[seq % ring] */
    size_t ring;
    unsigned *delay_us;     /* per seq, or NULL */
    atomic_size_t started, retrieved, max_ahead, ran;
    atomic_int busy[MAXW];
    atomic_int overlap;     /* two jobs ran at once on one worker number */
    size_t fail_at[2];      /* jobs that return a status (seq + 1 of them; 0 = none) */
    size_t threads;         /* pool_threads() of the pool running the jobs */
    pthread_t owner;
    atomic_int off_owner;   /* an inline job ran on another thread */
    atomic_int bad_worker;
} ctx;

static void pause_us(unsigned us)
{
    struct timespec ts = {0, (long)us * 1000L};
    nanosleep(&ts, NULL);
}

static int job(void *arg, size_t seq, size_t worker)
{
    ctx *c = arg;
    size_t s = atomic_fetch_add(&c->started, 1) + 1;
    size_t ahead = s - atomic_load(&c->retrieved);
    size_t m = atomic_load(&c->max_ahead);
    while (ahead > m && !atomic_compare_exchange_weak(&c->max_ahead, &m, ahead))
        ;
    if (worker >= MAXW || worker >= c->threads) {
        atomic_store(&c->bad_worker, 1);
        return 99;
    }
    if (atomic_exchange(&c->busy[worker], 1))
        atomic_store(&c->overlap, 1);
    if (!pthread_equal(pthread_self(), c->owner))
        atomic_store(&c->off_owner, 1);
    if (c->delay_us)
        pause_us(c->delay_us[seq]);
    c->out[seq % c->ring] = 2.385 * (double)seq + 0.125;
    atomic_store(&c->busy[worker], 0);
    atomic_fetch_add(&c->ran, 1);
    if (c->fail_at[0] && seq + 1 == c->fail_at[0])
        return 7;
    if (c->fail_at[1] && seq + 1 == c->fail_at[1])
        return 9;
    return 0;
}

static ctx *ctx_new(size_t ring, size_t n, unsigned max_delay_us, unsigned seed)
{
    ctx *c = calloc(1, sizeof *c);
    assert_non_null(c);
    c->ring = ring;
    c->out = calloc(ring, sizeof *c->out);
    assert_non_null(c->out);
    if (max_delay_us) {
        c->delay_us = malloc(n * sizeof *c->delay_us);
        assert_non_null(c->delay_us);
        srand(seed);
        for (size_t i = 0; i < n; i++)
            c->delay_us[i] = (unsigned)rand() % max_delay_us;
    }
    c->owner = pthread_self();
    c->threads = MAXW;
    return c;
}

static void ctx_free(ctx *c)
{
    free(c->out);
    free(c->delay_us);
    free(c);
}

/* Submits n jobs (numbered from first) as room allows and retrieves them; checks order and
 * values. */
static void run_ordered(pool *p, ctx *c, size_t first, size_t n)
{
    size_t next = first, want = first;
    n += first;
    while (want < n) {
        while (next < n && pool_room(p, 0)) {
            size_t seq;
            assert_int_equal(pool_submit(p, job, c, 0, &seq), POOL_OK);
            assert_int_equal(seq, next);
            next++;
        }
        size_t seq;
        int status = -1;
        assert_int_equal(pool_next(p, &seq, &status), POOL_OK);
        assert_int_equal(seq, want);
        assert_int_equal(status, 0);
        assert_true(c->out[seq % c->ring] == 2.385 * (double)seq + 0.125);
        c->out[seq % c->ring] = -1;  /* the slot is free again: a stale value would show */
        atomic_fetch_add(&c->retrieved, 1);
        want++;
    }
    size_t seq;
    int status;
    assert_int_equal(pool_next(p, &seq, &status), POOL_EEMPTY);
}

static void test_order_random_durations(void **state)
{
    (void)state;
    const size_t n = 400, window = 6;
    pool *p;
    assert_int_equal(pool_open(4, window, 0, &p), POOL_OK);
    assert_int_equal(pool_threads(p), 4);
    ctx *c = ctx_new(window, n, 900, 11);
    c->threads = pool_threads(p);
    run_ordered(p, c, 0, n);
    assert_int_equal(atomic_load(&c->ran), n);
    assert_false(atomic_load(&c->overlap));
    assert_false(atomic_load(&c->bad_worker));
    pool_close(p);
    ctx_free(c);
}

static void test_in_flight_bounded(void **state)
{
    (void)state;
    const size_t n = 300, window = 5;
    pool *p;
    assert_int_equal(pool_open(3, window, 0, &p), POOL_OK);
    ctx *c = ctx_new(window, n, 300, 5);
    run_ordered(p, c, 0, n);
    /* Started and not yet retrieved, seen from inside the jobs: never above the window. */
    assert_true(atomic_load(&c->max_ahead) <= window);
    assert_true(atomic_load(&c->max_ahead) >= 2);
    pool_close(p);
    ctx_free(c);
}

static void test_budget(void **state)
{
    (void)state;
    pool *p;
    assert_int_equal(pool_open(2, 10, 100, &p), POOL_OK);
    ctx *c = ctx_new(10, 10, 0, 1);
    assert_true(pool_room(p, 500));  /* nothing in flight: any cost is let through */
    assert_int_equal(pool_submit(p, job, c, 500, NULL), POOL_OK);
    assert_false(pool_room(p, 1));
    assert_int_equal(pool_submit(p, job, c, 1, NULL), POOL_EFULL);
    assert_int_equal(pool_pending(p), 1);
    int status;
    assert_int_equal(pool_next(p, NULL, &status), POOL_OK);
    assert_int_equal(pool_submit(p, job, c, 40, NULL), POOL_OK);
    assert_int_equal(pool_submit(p, job, c, 60, NULL), POOL_OK);
    assert_false(pool_room(p, 1));
    assert_true(pool_room(p, 0));
    assert_int_equal(pool_next(p, NULL, &status), POOL_OK);
    assert_true(pool_room(p, 40));
    assert_false(pool_room(p, 41));
    assert_int_equal(pool_next(p, NULL, &status), POOL_OK);
    assert_int_equal(pool_pending(p), 0);
    pool_close(p);
    ctx_free(c);
}

static void test_error_from_one_job(void **state)
{
    (void)state;
    const size_t n = 5000;
    pool *p;
    assert_int_equal(pool_open(3, 8, 0, &p), POOL_OK);
    ctx *c = ctx_new(8, n, 50, 3);
    c->fail_at[0] = 38;  /* seq 37 fails with 7 */
    c->fail_at[1] = 30;  /* seq 29 with 9: earlier in order, so it is the one reported */
    size_t failed = 0;
    assert_int_equal(pool_for(p, n, job, c, &failed), 9);
    assert_int_equal(failed, 29);
    /* No job is submitted after the failure was seen: at most a window more ran. */
    assert_true(atomic_load(&c->ran) <= 30 + 8);
    assert_int_equal(pool_pending(p), 0);
    /* The pool stays usable after a failed run. */
    c->fail_at[0] = c->fail_at[1] = 0;
    atomic_store(&c->ran, 0);
    assert_int_equal(pool_for(p, 64, job, c, NULL), 0);
    assert_int_equal(atomic_load(&c->ran), 64);
    pool_close(p);
    ctx_free(c);
}

static void test_inline(void **state)
{
    (void)state;
    for (size_t threads = 0; threads <= 1; threads++) {
        pool *p;
        assert_int_equal(pool_open(threads, 16, 0, &p), POOL_OK);
        assert_int_equal(pool_threads(p), 1);
        ctx *c = ctx_new(1, 50, 0, 1);
        c->threads = 1;
        /* The job runs inside pool_submit: its result is there before pool_next. */
        assert_int_equal(pool_submit(p, job, c, 0, NULL), POOL_OK);
        assert_true(c->out[0] == 0.125);
        assert_false(pool_room(p, 0));
        assert_int_equal(pool_submit(p, job, c, 0, NULL), POOL_EFULL);
        int status = -1;
        assert_int_equal(pool_next(p, NULL, &status), POOL_OK);
        assert_int_equal(status, 0);
        atomic_fetch_add(&c->retrieved, 1);
        run_ordered(p, c, 1, 49);
        assert_false(atomic_load(&c->off_owner));
        assert_int_equal(atomic_load(&c->max_ahead), 1);
        c->fail_at[0] = 3;
        size_t failed = 0;
        atomic_store(&c->ran, 0);
        assert_int_equal(pool_for(p, 10, job, c, &failed), 7);
        assert_int_equal(failed, 2);
        assert_int_equal(atomic_load(&c->ran), 3);  /* inline stops at once */
        pool_close(p);
        ctx_free(c);
    }
}

static int sum_job(void *arg, size_t seq, size_t worker)
{
    (void)worker;
    uint64_t *v = arg;
    v[seq] = (uint64_t)seq * 3 + 1;
    return 0;
}

static void test_many_jobs(void **state)
{
    (void)state;
    const size_t n = 50000;
    uint64_t *v = calloc(n, sizeof *v);
    assert_non_null(v);
    pool *p;
    assert_int_equal(pool_open(3, 0, 0, &p), POOL_OK);
    assert_int_equal(pool_for(p, n, sum_job, v, NULL), 0);
    uint64_t sum = 0;
    for (size_t i = 0; i < n; i++)
        sum += v[i];
    /* sum of 3i + 1 over i < n */
    assert_true(sum == 3 * (uint64_t)n * (n - 1) / 2 + n);
    pool_close(p);
    free(v);
}

static void test_close_with_pending(void **state)
{
    (void)state;
    pool *p;
    assert_int_equal(pool_open(2, 8, 0, &p), POOL_OK);
    ctx *c = ctx_new(8, 8, 2000, 9);
    for (size_t i = 0; i < 8; i++)
        assert_int_equal(pool_submit(p, job, c, 0, NULL), POOL_OK);
    pool_close(p);  /* drops what had not started, waits for what had */
    assert_true(atomic_load(&c->ran) <= 8);
    assert_false(atomic_load(&c->overlap));
    ctx_free(c);
    pool_close(NULL);
}

static void test_empty_and_messages(void **state)
{
    (void)state;
    pool *p;
    assert_int_equal(pool_open(2, 3, 0, &p), POOL_OK);
    size_t seq;
    int status;
    assert_int_equal(pool_next(p, &seq, &status), POOL_EEMPTY);
    assert_int_equal(pool_for(p, 0, sum_job, NULL, NULL), 0);
    pool_close(p);
    const char *seen[POOL_EEMPTY + 1];
    for (int k = POOL_OK; k <= POOL_EEMPTY; k++) {
        seen[k] = pool_strerror(k);
        assert_non_null(seen[k]);
        for (int j = 0; j < k; j++)
            assert_string_not_equal(seen[j], seen[k]);
    }
    assert_non_null(pool_strerror(1234));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_order_random_durations),
        cmocka_unit_test(test_in_flight_bounded),
        cmocka_unit_test(test_budget),
        cmocka_unit_test(test_error_from_one_job),
        cmocka_unit_test(test_inline),
        cmocka_unit_test(test_many_jobs),
        cmocka_unit_test(test_close_with_pending),
        cmocka_unit_test(test_empty_and_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
