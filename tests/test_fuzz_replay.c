/* test_fuzz_replay.c - replays through every libFuzzer harness but the C3D reader's (that one
 * is test_c3d_malformed's) the seeds it starts from (tests/fuzz/seeds/NAME) and every input
 * it ever crashed or hung on (tests/fuzz/regress/NAME), so `make test` keeps them fixed under
 * the sanitizers.  The harnesses are compiled in here with their entry points renamed; each
 * traps on a broken invariant, which fails this program. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define LLVMFuzzerTestOneInput fuzz_csv_one
#include "fuzz/fuzz_csv.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_names_one
#include "fuzz/fuzz_names.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_formula_one
#include "fuzz/fuzz_formula.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_whatif_one
#include "fuzz/fuzz_whatif.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_trial_rec_one
#include "fuzz/fuzz_trial_rec.c"
#undef LLVMFuzzerTestOneInput

static uint8_t *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, len = 0;
    uint8_t *b = malloc(cap);
    size_t got;
    while (b && (got = fread(b + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) {
            uint8_t *nb = realloc(b, cap *= 2);
            if (!nb)
                free(b);
            b = nb;
        }
    }
    fclose(f);
    *n = len;
    return b;
}

/* Runs every file of dir through fn; returns how many, each taking at most 10 s (the
 * fuzzer's hang limit). */
static size_t replay_dir(const char *dir, int (*fn)(const uint8_t *, size_t))
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *e;
    size_t count = 0;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.' || strcmp(e->d_name, "README") == 0)
            continue;
        char p[4096];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        size_t n = 0;
        uint8_t *b = slurp(p, &n);
        if (!b)
            fail_msg("cannot read %s", p);
        clock_t t0 = clock();
        fn(b, n);
        double s = (double)(clock() - t0) / CLOCKS_PER_SEC;
        if (s > 10)
            fail_msg("%s took %.1f s (a hang)", p, s);
        free(b);
        count++;
    }
    closedir(d);
    return count;
}

static void replay(const char *name, int (*fn)(const uint8_t *, size_t), size_t min_seeds)
{
    char dir[256];
    snprintf(dir, sizeof dir, "tests/fuzz/seeds/%s", name);
    size_t seeds = replay_dir(dir, fn);
    snprintf(dir, sizeof dir, "tests/fuzz/regress/%s", name);
    size_t regress = replay_dir(dir, fn);
    fprintf(stderr, "fuzz_%s: %zu seeds, %zu regressions replayed\n", name, seeds, regress);
    assert_true(seeds >= min_seeds);
}

static void test_csv(void **state)
{
    (void)state;
    replay("csv", fuzz_csv_one, 3);
}

static void test_names(void **state)
{
    (void)state;
    replay("names", fuzz_names_one, 3);
}

static void test_formula(void **state)
{
    (void)state;
    /* tests/fuzz/regress/formula holds the two crossed-term formulas the parser once expanded
     * in exponential time (hangs the fuzzer found; STATS_FORMULA_MAX_TERMS now refuses them). */
    replay("formula", fuzz_formula_one, 3);
}

static void test_whatif(void **state)
{
    (void)state;
    replay("whatif", fuzz_whatif_one, 3);
}

static void test_trial_rec(void **state)
{
    (void)state;
    replay("trial_rec", fuzz_trial_rec_one, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv),     cmocka_unit_test(test_names),     cmocka_unit_test(test_formula),
        cmocka_unit_test(test_whatif),  cmocka_unit_test(test_trial_rec),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
