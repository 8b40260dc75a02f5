/* test_sqlite_ext.c - the loadable extension (ext/pitchlab_sqlite.c, build/.../pitchlab_sqlite.so):
 * a database written by pitchlab (cycle curves, a Newton-Euler series stored relative to the
 * Lagrangian one) is read through the cycle views by
 *   - the sqlite3 shell (Debian's sqlite3 package) with `.load`, giving the same values, digit
 *     for digit, as pitchlab's own connection; without `.load` the shell stops with "no such
 *     function" instead of reading anything;
 *   - a plain SQLite connection of this process that loads the extension, where deleting the
 *     Lagrangian row (the trigger of migration 018 calls pitchlab_resolve) keeps the
 *     Newton-Euler values.
 * The expected values are pitchlab's own reading of the same rows. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/db.h"
#include "base/err.h"
#include "testutil.h"

typedef struct ext_state {
    char tmpdir[256];
    char so[2048]; /* the extension next to this build's tests/ folder */
} ext_state;

static int setup(void **state)
{
    ext_state *s = *state;
    return tu_mkdtemp(s->tmpdir, sizeof s->tmpdir, "test_sqlite_ext");
}

static int teardown(void **state)
{
    ext_state *s = *state;
    return tu_rmtree(s->tmpdir);
}

static void exec(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK)
        fail_msg("%s: %s", sql, msg ? msg : "?");
}

/* The one text value of sql; malloc'd. */
static char *q_text(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    const char *t = (const char *)sqlite3_column_text(st, 0);
    char *out = strdup(t ? t : "");
    assert_non_null(out);
    sqlite3_finalize(st);
    return out;
}

/* Every value of the three cycle views, in order, as text of 17 significant digits. */
static const char *const query =
    "SELECT (SELECT group_concat(v, ',') FROM (SELECT printf('%!.17g', coalesce(gh_rotation, -999)) || ' ' || "
    "printf('%!.17g', coalesce(wrist_pronation_vel, -999)) AS v FROM cycle ORDER BY trial_id, point)) || ';' || "
    "(SELECT group_concat(v, ',') FROM (SELECT model || printf('%!.17g', coalesce(gh_rotation_net_nm, -999)) || ' ' "
    "|| printf('%!.17g', coalesce(elbow_flexion_infraspinatus_nm, -999)) AS v FROM cycle_moment "
    "ORDER BY trial_id, model, point)) || ';' || "
    "(SELECT group_concat(v, ',') FROM (SELECT printf('%!.17g', coalesce(wrist_prox_moment_z_nm, -999)) AS v "
    "FROM cycle_load ORDER BY trial_id, model, point))";

static void insert_series(sqlite3 *db, const char *sql, const char *model, const double *v, size_t np, size_t nc,
                          const char *ref_sql)
{
    sqlite3_stmt *st, *ref = NULL;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    int i = 1;
    if (model)
        sqlite3_bind_text(st, i++, model, -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, i++, (sqlite3_int64)np);
    if (ref_sql) {
        assert_int_equal(sqlite3_prepare_v2(db, ref_sql, -1, &ref, NULL), SQLITE_OK);
        assert_int_equal(sqlite3_step(ref), SQLITE_ROW);
        assert_int_equal(db_bind_series_ref(st, i, v, np * nc, nc, sqlite3_column_blob(ref, 0),
                                            (size_t)sqlite3_column_bytes(ref, 0)),
                         SQLITE_OK);
    } else {
        assert_int_equal(db_bind_series(st, i, v, np * nc, nc), SQLITE_OK);
    }
    assert_int_equal(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(ref);
    sqlite3_finalize(st);
}

/* A database with one trial's cycle, cycle_moment (both models, the Newton-Euler one relative)
 * and cycle_load; returns pitchlab's reading of the query. */
static char *make_db(const char *path)
{
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    exec(db, "INSERT INTO trial (id, path, content_hash, bytes, frames, n_markers, n_analog, imported_at, "
             "pitchlab_version) VALUES (4, '/e.c3d', 'h', 1, 3, 0, 0, 'now', 'v')");
    const size_t np = 101;
    double *v = malloc(np * 36 * sizeof *v), *w = malloc(np * 36 * sizeof *w);
    assert_non_null(v);
    assert_non_null(w);
    for (size_t p = 0; p < np; p++)
        for (size_t c = 0; c < 36; c++) {
            v[p * 36 + c] = 30 * sin(0.06 * (double)p + 0.5 * (double)c) + 0.1 * (double)c;
            w[p * 36 + c] = v[p * 36 + c] + (p < 60 ? 0.2 * cos(0.05 * (double)p) : 0);
        }
    v[7 * 20 + 19] = NAN; /* a missing value in cycle */
    assert_int_equal(db_cycle_points(db, np, &err), PL_OK);
    insert_series(db, "INSERT INTO cycle_series (trial_id, points, data) VALUES (4, ?1, ?2)", NULL, v, np, 20, NULL);
    const char *cm = "INSERT INTO cycle_moment_series (trial_id, model, points, data) VALUES (4, ?1, ?2, ?3)";
    insert_series(db, cm, "lagrange", v, np, 28, NULL);
    insert_series(db, cm, "newton", w, np, 28, "SELECT data FROM cycle_moment_series WHERE model = 'lagrange'");
    insert_series(db, "INSERT INTO cycle_load_series (trial_id, model, points, data) VALUES (4, ?1, ?2, ?3)",
                  "lagrange", v, np, 36, NULL);
    free(v);
    free(w);
    char *want = q_text(db, query);
    db_close(db);
    return want;
}

/* Runs the sqlite3 shell on path with script (written to a file); its stdout into out. */
static int run_shell(const ext_state *s, const char *path, const char *script, char *out, size_t n)
{
    char sf[400], cmd[1000];
    snprintf(sf, sizeof sf, "%s/script.sql", s->tmpdir);
    FILE *f = fopen(sf, "w");
    assert_non_null(f);
    fputs(script, f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "sqlite3 -batch -bail '%s' < '%s' 2>&1", path, sf);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(out, 1, n - 1, p);
    out[got] = '\0';
    while (got && (out[got - 1] == '\n' || out[got - 1] == '\r'))
        out[--got] = '\0';
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void test_shell_reads_views(void **state)
{
    ext_state *s = *state;
    if (system("command -v sqlite3 >/dev/null 2>&1") != 0)
        fail_msg("the sqlite3 shell is missing: apt-get install sqlite3 (the Makefile's DEBS)");
    char path[400];
    snprintf(path, sizeof path, "%s/shell.db", s->tmpdir);
    char *want = make_db(path);
    assert_true(strlen(want) > 1000);
    assert_non_null(strstr(want, "newton"));
    size_t n = strlen(want) + 4096;
    char *script = malloc(strlen(query) + 4096), *out = malloc(n);
    assert_non_null(script);
    assert_non_null(out);
    snprintf(script, strlen(query) + 4096, ".load '%s'\n%s;\n", s->so, query);
    assert_int_equal(run_shell(s, path, script, out, n), 0);
    assert_string_equal(out, want);
    /* Without the extension: a clear stop, never a value. */
    snprintf(script, strlen(query) + 4096, "SELECT count(gh_rotation_net_nm) FROM cycle_moment;\n");
    assert_int_not_equal(run_shell(s, path, script, out, n), 0);
    assert_non_null(strstr(out, "no such table: main.pitchlab_points")); /* the views read series through it */
    free(script);
    free(out);
    free(want);
}

static void test_plain_connection(void **state)
{
    ext_state *s = *state;
    char path[400];
    snprintf(path, sizeof path, "%s/plain.db", s->tmpdir);
    char *want = make_db(path);
    sqlite3 *db;
    assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_enable_load_extension(db, 1), SQLITE_OK);
    char *msg = NULL;
    if (sqlite3_load_extension(db, s->so, NULL, &msg) != SQLITE_OK)
        fail_msg("loading %s: %s", s->so, msg ? msg : "?");
    char *got = q_text(db, query);
    assert_string_equal(got, want);
    free(got);
    /* Deleting the reference resolves the relative row first: the Newton-Euler values stay. */
    char *before = q_text(db, "SELECT group_concat(printf('%!.17g', gh_abduction_net_nm), ',') FROM "
                              "(SELECT gh_abduction_net_nm FROM cycle_moment WHERE model = 'newton' ORDER BY point)");
    exec(db, "DELETE FROM cycle_moment_series WHERE model = 'lagrange'");
    char *after = q_text(db, "SELECT group_concat(printf('%!.17g', gh_abduction_net_nm), ',') FROM "
                             "(SELECT gh_abduction_net_nm FROM cycle_moment WHERE model = 'newton' ORDER BY point)");
    assert_string_equal(before, after);
    assert_true(strlen(after) > 500);
    free(before);
    free(after);
    free(want);
    sqlite3_close(db);
}

int main(int argc, char **argv)
{
    (void)argc;
    static ext_state s;
    /* build/<flavour>/tests/test_sqlite_ext -> build/<flavour>/pitchlab_sqlite.so */
    const char *slash = strrchr(argv[0], '/');
    int dir = slash ? (int)(slash - argv[0]) : 0;
    if (dir > 0)
        snprintf(s.so, sizeof s.so, "%.*s/../pitchlab_sqlite.so", dir, argv[0]);
    else
        snprintf(s.so, sizeof s.so, "../pitchlab_sqlite.so");
    if (s.so[0] != '/') { /* the shell runs elsewhere: an absolute path */
        char cwd[512], rel[sizeof s.so];
        assert_non_null(getcwd(cwd, sizeof cwd));
        memcpy(rel, s.so, sizeof rel);
        int w = snprintf(s.so, sizeof s.so, "%.511s/%.1400s", cwd, rel);
        assert_true(w > 0 && (size_t)w < sizeof s.so);
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_prestate_setup_teardown(test_shell_reads_views, setup, teardown, &s),
        cmocka_unit_test_prestate_setup_teardown(test_plain_connection, setup, teardown, &s),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
