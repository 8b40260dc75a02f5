/* test_merge.c - shards (src/base/shard.h) and their merge (src/ingest/merge.h).
 *
 * The partition function is checked against FNV-1a's published test vectors.  The merge is
 * checked against a second path to the same database: a synthetic cohort imported and
 * computed once into one database, and in four shards (import subjects/trials/c3d and
 * compute with --shard K/4) merged into another; every table must hold the same rows, with
 * ids replaced by what they stand for (the trial's path, the pitcher's code), and a mixed
 * model fitted on both must agree.  Merging again changes nothing; a shard that disagrees
 * with the target is refused whole. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/db.h"
#include "fit/fit.h"
#include "ingest/ingest.h"
#include "ingest/merge.h"
#include "base/sbuf.h"
#include "base/shard.h"
#include "synth/synth.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_merge_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd);
}

/* ---- the partition ------------------------------------------------------------------ */

static void test_shard_parse(void **state)
{
    (void)state;
    shard_spec s = {9, 9};
    assert_int_equal(shard_parse("3/7", &s), 0);
    assert_int_equal(s.k, 3);
    assert_int_equal(s.n, 7);
    assert_int_equal(shard_parse("1/1", &s), 0);
    const char *bad[] = {"", "0/4", "5/4", "2/0", "2", "2/", "/4", "a/4", "2/4x", "-1/4", "1/65536", "2/ 4", NULL};
    for (const char **b = bad; *b; b++) {
        s.k = s.n = 77;
        assert_int_equal(shard_parse(*b, &s), -1);
        assert_int_equal(s.k, 77);
    }
    assert_int_equal(shard_parse(NULL, &s), -1);
}

static void test_shard_of(void **state)
{
    (void)state;
    /* FNV-1a 64-bit test vectors (Fowler, Noll, Vo: the reference test suite). */
    const struct {
        const char *key;
        unsigned long long fnv;
    } v[] = {{"", 0xcbf29ce484222325ull}, {"a", 0xaf63dc4c8601ec8cull}, {"foobar", 0x85944171f73967e8ull}};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        for (unsigned n = 1; n < 40; n += 3)
            assert_int_equal(shard_of(v[i].key, n), (unsigned)(v[i].fnv % n) + 1);
    shard_spec s = {2, 5};
    size_t count[6] = {0};
    char code[32];
    for (int i = 0; i < 5000; i++) {
        snprintf(code, sizeof code, "P%04d", i);
        unsigned k = shard_of(code, 5);
        assert_true(k >= 1 && k <= 5);
        count[k]++;
        assert_int_equal(shard_has(&s, code), k == 2);
    }
    for (int k = 1; k <= 5; k++) /* 1000 expected each; 5 SD is about 140 */
        assert_true(count[k] > 860 && count[k] < 1140);
    assert_int_equal(shard_has(NULL, "x"), 1);
    shard_spec all = {0, 0};
    assert_int_equal(shard_has(&all, "x"), 1);
}

/* ---- the merge ---------------------------------------------------------------------- */

static sqlite3 *open_db(const char *name)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    sqlite3 *db;
    pl_err err;
    if (db_open(path, DB_OPEN_CREATE, &db, &err) != PL_OK)
        fail_msg("%s: %s", path, err.msg);
    return db;
}

/* Imports the cohort in dir (one shard of it, or all with s = NULL) and computes both
 * models. */
static void import_and_compute(sqlite3 *db, const char *dir, const shard_spec *s, FILE *devnull)
{
    char path[400];
    size_t rows;
    pl_err err;
    snprintf(path, sizeof path, "%s/subjects.csv", dir);
    assert_int_equal(ingest_subjects_csv_shard(db, path, s, &rows, &err), PL_OK);
    snprintf(path, sizeof path, "%s/trials.csv", dir);
    assert_int_equal(ingest_trials_csv_shard(db, path, s, &rows, &err), PL_OK);
    ingest_options io = {.msg = devnull, .jobs = 2};
    if (s)
        io.shard = *s;
    ingest_stats ist;
    char *paths[] = {(char *)dir};
    assert_int_equal(ingest_c3d(db, paths, 1, &io, &ist, &err), PL_OK);
    compute_kin_options ko = {.jobs = 2, .msg = devnull};
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .jobs = 2, .msg = devnull};
    if (s)
        ko.shard = dopt.shard = *s;
    compute_kin_stats ks;
    compute_dyn_stats ds;
    assert_int_equal(compute_kin(db, &ko, &ks, &err), PL_OK);
    assert_int_equal(ks.failed, 0);
    assert_int_equal(compute_dyn_run(db, &dopt, &ds, &err), PL_OK);
    assert_int_equal(ds.failed, 0);
}

static long long count(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

/* The rows of `table` in schema `db` as a SELECT with every id replaced by what it stands
 * for: columns named id or *_id and times (*_at) are left out, and a table that refers to a
 * trial, pitcher or session gets that trial's path or that pitcher's code in front. */
static void natural_rows(sqlite3 *db, const char *schema, const char *table, sbuf *q)
{
    char sql[300];
    snprintf(sql, sizeof sql, "PRAGMA %s.table_info(%s)", schema, table);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    sbuf cols = {0};
    int has_trial = 0, has_pitcher = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        const char *c = (const char *)sqlite3_column_text(st, 1);
        size_t n = strlen(c);
        if (!strcmp(c, "trial_id"))
            has_trial = 1;
        if (!strcmp(c, "pitcher_id"))
            has_pitcher = 1;
        if (!strcmp(c, "id") || (n > 3 && !strcmp(c + n - 3, "_id")) || (n > 3 && !strcmp(c + n - 3, "_at")))
            continue;
        sbuf_addf(&cols, ", x.\"%s\"", c);
    }
    sqlite3_finalize(st);
    sbuf_adds(q, "SELECT ");
    if (has_trial)
        sbuf_addf(q, "(SELECT path FROM %s.trial t WHERE t.id = x.trial_id)", schema);
    else
        sbuf_adds(q, "'-'");
    if (has_pitcher)
        sbuf_addf(q, ", (SELECT code FROM %s.pitcher p WHERE p.id = x.pitcher_id)", schema);
    sbuf_addf(q, "%s FROM %s.\"%s\" x", sbuf_str(&cols), schema, table);
    sbuf_free(&cols);
}

/* Every row of every merged table of main is in `other` and the other way round. */
static void assert_same_tables(sqlite3 *db)
{
    static const char *const tables[] = {
        "pitcher", "anthropometrics", "session", "trial", "trial_manifest", "marker", "analog_channel", "event",
        "force_platform", "c3d_parameter", "trial_kinematics", "trial_event", "cycle", "trial_dynamics",
        "cycle_moment", "event_moment", "model_param", NULL};
    for (const char *const *t = tables; *t; t++) {
        sbuf fa = {0}, fb = {0}, q = {0};
        natural_rows(db, "main", *t, &fa);
        natural_rows(db, "other", *t, &fb);
        long long na = 0, nb = 0;
        sbuf_addf(&q, "SELECT count(*) FROM (%s)", sbuf_str(&fa));
        na = count(db, sbuf_str(&q));
        sbuf_reset(&q);
        sbuf_addf(&q, "SELECT count(*) FROM (%s)", sbuf_str(&fb));
        nb = count(db, sbuf_str(&q));
        if (na != nb)
            fail_msg("%s: %lld rows merged, %lld in the single database", *t, na, nb);
        sbuf_reset(&q);
        sbuf_addf(&q, "SELECT count(*) FROM (%s EXCEPT %s)", sbuf_str(&fa), sbuf_str(&fb));
        long long d1 = count(db, sbuf_str(&q));
        sbuf_reset(&q);
        sbuf_addf(&q, "SELECT count(*) FROM (%s EXCEPT %s)", sbuf_str(&fb), sbuf_str(&fa));
        long long d2 = count(db, sbuf_str(&q));
        if (d1 || d2)
            fail_msg("%s: %lld merged rows not in the single database, %lld the other way", *t, d1, d2);
        sbuf_free(&q);
        sbuf_free(&fa);
        sbuf_free(&fb);
    }
}

static void assert_same_fit(sqlite3 *a, sqlite3 *b)
{
    fit_options o;
    fit_options_default(&o);
    fit_result *ra = NULL, *rb = NULL;
    pl_err err;
    const char *f = "max_external_rotation_deg ~ pitch_type + trunk_lean_br_deg + (1 | pitcher)";
    if (fit_run(a, "pitch_summary", f, &o, &ra, &err) != PL_OK)
        fail_msg("fit on the merged database: %s", err.msg);
    assert_int_equal(fit_run(b, "pitch_summary", f, &o, &rb, &err), PL_OK);
    assert_int_equal(ra->n_used, rb->n_used);
    assert_int_equal(ra->p, rb->p);
    assert_true(ra->n_used >= 8);
    for (size_t i = 0; i < ra->p; i++) {
        double ea = ra->inference[0].coef[i].estimate, eb = rb->inference[0].coef[i].estimate;
        assert_true(fabs(ea - eb) <= 1e-9 * (1 + fabs(eb)));
    }
    assert_true(fabs(ra->sigma - rb->sigma) <= 1e-9 * rb->sigma);
    fit_result_free(ra);
    fit_result_free(rb);
}

static void test_merge_equals_single(void **state)
{
    (void)state;
    synth_options so;
    synth_options_default(&so);
    so.n_pitchers = 6;
    so.type_mask = (1u << SYNTH_FF) | (1u << SYNTH_CB);
    so.pitches = 2;
    so.seed = 11;
    so.threads = 2;
    synth_cohort *c;
    synth_error se;
    assert_int_equal(synth_cohort_alloc(&so, &c, &se), SYNTH_OK);
    char dir[300];
    snprintf(dir, sizeof dir, "%s/cohort", tmpdir);
    synth_summary sum;
    assert_int_equal(synth_cohort_write(c, dir, &sum, &se), SYNTH_OK);
    synth_cohort_free(c);
    FILE *devnull = fopen("/dev/null", "w");
    assert_non_null(devnull);

    sqlite3 *single = open_db("single.db");
    import_and_compute(single, dir, NULL, devnull);
    sqlite3 *all = open_db("all.db");
    long long trials = 0;
    for (unsigned k = 1; k <= 4; k++) {
        char name[32];
        snprintf(name, sizeof name, "shard%u.db", k);
        sqlite3 *s = open_db(name);
        shard_spec sp = {k, 4};
        import_and_compute(s, dir, &sp, devnull);
        trials += count(s, "SELECT count(*) FROM trial");
        db_close(s);
    }
    /* Each trial in exactly one shard. */
    assert_int_equal(trials, count(single, "SELECT count(*) FROM trial"));

    pl_err err;
    ingest_merge_stats ms;
    char path[400];
    for (unsigned k = 1; k <= 4; k++) {
        snprintf(path, sizeof path, "%s/shard%u.db", tmpdir, k);
        if (ingest_merge_database(all, path, &ms, &err) != PL_OK)
            fail_msg("merge %s: %s", path, err.msg);
        assert_true(ms.copied > 0);
    }
    snprintf(path, sizeof path, "%s/single.db", tmpdir);
    sqlite3_stmt *at;
    assert_int_equal(sqlite3_prepare_v2(all, "ATTACH DATABASE ?1 AS other", -1, &at, NULL), SQLITE_OK);
    sqlite3_bind_text(at, 1, path, -1, SQLITE_STATIC);
    assert_int_equal(sqlite3_step(at), SQLITE_DONE);
    sqlite3_finalize(at);
    assert_same_tables(all);
    assert_int_equal(sqlite3_exec(all, "DETACH DATABASE other", NULL, NULL, NULL), SQLITE_OK);
    assert_same_fit(all, single);

    /* Again: nothing new. */
    long long before = count(all, "SELECT count(*) FROM marker");
    snprintf(path, sizeof path, "%s/shard2.db", tmpdir);
    assert_int_equal(ingest_merge_database(all, path, &ms, &err), PL_OK);
    assert_int_equal(ms.copied, 0);
    assert_true(ms.matched > 0);
    assert_int_equal(count(all, "SELECT count(*) FROM marker"), before);

    /* A shard that disagrees: refused whole, naming the table and column. */
    sqlite3 *s3 = open_db("shard3.db");
    assert_int_equal(sqlite3_exec(s3, "UPDATE trial SET frames = frames + 1 WHERE id = (SELECT max(id) FROM trial)",
                                  NULL, NULL, NULL),
                     SQLITE_OK);
    db_close(s3);
    long long rows = count(all, "SELECT count(*) FROM trial") + count(all, "SELECT count(*) FROM cycle");
    snprintf(path, sizeof path, "%s/shard3.db", tmpdir);
    assert_int_equal(ingest_merge_database(all, path, &ms, &err), PL_EDATA);
    assert_non_null(strstr(err.msg, "shard3.db"));
    assert_non_null(strstr(err.msg, "trial"));
    assert_non_null(strstr(err.msg, "frames"));
    assert_int_equal(count(all, "SELECT count(*) FROM trial") + count(all, "SELECT count(*) FROM cycle"), rows);

    /* Not a database, not there. */
    snprintf(path, sizeof path, "%s/subjects.csv", dir);
    assert_int_not_equal(ingest_merge_database(all, path, &ms, &err), PL_OK);
    snprintf(path, sizeof path, "%s/none.db", tmpdir);
    assert_int_equal(ingest_merge_database(all, path, &ms, &err), PL_EIO);
    assert_non_null(strstr(err.msg, "none.db"));

    db_close(all);
    db_close(single);
    fclose(devnull);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shard_parse),
        cmocka_unit_test(test_shard_of),
        cmocka_unit_test(test_merge_equals_single),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
