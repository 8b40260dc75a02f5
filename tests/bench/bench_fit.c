/* bench_fit.c - `make bench`, statistics part (fit times, against lme4's when R is installed).
 *
 * Fit times of the simulated pitching cohort (../shared/data/stats/sim_cohort_6335.csv,
 * 181 pitchers x 35 pitches) and of a cohort 100 times larger generated here with the same
 * design and true parameters (README of the stats data: 18,100 pitchers, 633,500 pitches,
 * plus a small true trunk-lean slope SD so that the slope model is not at a boundary), for
 *   y ~ pitch_type + trunk_lean_deg + (1 | pitcher_id)                 (random intercept)
 *   y ~ pitch_type + trunk_lean_deg + (trunk_lean_deg | pitcher_id)    (random slope)
 * Every time is CPU time (user + system), so that a machine shared with other work measures
 * the work done, not the wait; the load average is printed beside it.  Three pitchlab times
 * per model: the fitter alone (stats_lmm_fit_formula on columns in memory), the stage in this
 * process (fit_run: reading the view, fit, Satterthwaite df, Type III, emmeans and pairwise,
 * storing), and the whole `pitchlab fit` command run as a child process on the same database
 * (its CPU time from wait4, start-up and schema check included).  When Rscript with lme4 is
 * installed, R's lmer() on the same data is timed in the same run, the data read and its
 * factors made before the clock starts (system.time: user.self + sys.self), and lmerTest's
 * lmer() + summary(), the stage's counterpart; the ratios and the REML criteria of both are
 * printed.  Each time is the least of the repetitions (5 on the small cohort, 3 on the large;
 * the command's repetitions run both before and after R's, as the load of a shared machine
 * changes from minute to minute).
 * When R or lme4 is missing and the bench runs as root it installs r-cran-lme4 and
 * r-cran-lmertest with apt-get first; otherwise it says R is absent (PITCHLAB_BENCH_NO_R=1
 * skips R altogether).  Target: the whole command at least 10x faster than lmer() alone at
 * 633,500 rows.
 *
 * Usage: bench_fit [WORK_DIR [PITCHLAB_BINARY]]   (defaults build/bench and ./pitchlab) */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "base/db.h"
#include "fit/fit.h"
#include "ingest/ingest.h"
#include "stats/lmm.h"

#define BENCH_SMALL_REPS 5
#define BENCH_BIG_REPS 3
#define BENCH_BIG_FACTOR 100

static const char *const pitch_types[5] = {"FF", "SI", "SL", "CU", "CH"};
static const char *const formulas[2] = {
    "elbow_varus_moment_nm ~ pitch_type + trunk_lean_deg + (1 | pitcher_id)",
    "elbow_varus_moment_nm ~ pitch_type + trunk_lean_deg + (trunk_lean_deg | pitcher_id)"};

/* CPU time of this process (user + system). */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double load1(void)
{
    double l[1];
    return getloadavg(l, 1) == 1 ? l[0] : NAN;
}

/* splitmix64 and Box-Muller: a fixed, portable stream, so every run fits the same data. */
static uint64_t rng_state = 20250601u;
static double unif(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void) { return sqrt(-2 * log(unif())) * cos(6.283185307179586 * unif()); }

/* The cohort as columns. */
typedef struct cohort {
    size_t n;
    char **pitcher;
    const char **type;
    double *lean, *y;
} cohort;

static void cohort_free(cohort *c)
{
    for (size_t i = 0; c->pitcher && i < c->n; i++)
        free(c->pitcher[i]);
    free(c->pitcher);
    free((void *)c->type);
    free(c->lean);
    free(c->y);
}

static int cohort_alloc(cohort *c, size_t n)
{
    c->n = n;
    c->pitcher = calloc(n, sizeof *c->pitcher);
    c->type = calloc(n, sizeof *c->type);
    c->lean = malloc(n * sizeof *c->lean);
    c->y = malloc(n * sizeof *c->y);
    return c->pitcher && c->type && c->lean && c->y ? 0 : -1;
}

/* README's generating model: 5 types x 7 pitches per pitcher. */
static int generate(cohort *c, size_t pitchers, const char *csv)
{
    static const double effect[5] = {0, -1.8, -4.2, -6.5, -9.0}, shift[5] = {0, 0, 1, 2.5, -1};
    if (cohort_alloc(c, pitchers * 35))
        return -1;
    FILE *f = fopen(csv, "w");
    if (!f)
        return -1;
    fprintf(f, "pitcher_id,pitch_type,pitch_number,trunk_lean_deg,elbow_varus_moment_nm\n");
    size_t i = 0;
    for (size_t p = 0; p < pitchers; p++) {
        double mean_lean = 20 + 7 * gauss(), u = 11 * gauss(), slope = 0.45 + 0.15 * gauss();
        char id[16];
        snprintf(id, sizeof id, "P%06zu", p + 1);
        for (int t = 0; t < 5; t++)
            for (int k = 1; k <= 7; k++, i++) {
                double lean = mean_lean + shift[t] + 3 * gauss();
                double y = 90 + effect[t] + slope * lean + u + 6.5 * gauss();
                c->pitcher[i] = strdup(id);
                c->type[i] = pitch_types[t];
                c->lean[i] = lean;
                c->y[i] = y;
                fprintf(f, "%s,%s,%d,%.17g,%.17g\n", id, pitch_types[t], k, lean, y);
            }
    }
    return fclose(f) == 0 && i == c->n ? 0 : -1;
}

/* Reads the shared cohort CSV (no quoting, header as generated above). */
static int read_csv(cohort *c, const char *csv)
{
    FILE *f = fopen(csv, "r");
    if (!f)
        return -1;
    char line[512];
    size_t n = 0;
    while (fgets(line, sizeof line, f))
        n++;
    rewind(f);
    if (n < 2 || cohort_alloc(c, n - 1) || !fgets(line, sizeof line, f)) {
        fclose(f);
        return -1;
    }
    size_t i = 0;
    while (i < c->n && fgets(line, sizeof line, f)) {
        char id[32], type[8];
        int num;
        if (sscanf(line, "%31[^,],%7[^,],%d,%lf,%lf", id, type, &num, &c->lean[i], &c->y[i]) != 5)
            break;
        int t = 0;
        while (t < 5 && strcmp(type, pitch_types[t]))
            t++;
        if (t == 5)
            break;
        c->type[i] = pitch_types[t];
        c->pitcher[i++] = strdup(id);
    }
    fclose(f);
    return i == c->n ? 0 : -1;
}

static double time_fitter(const cohort *c, const char *formula_text, int reps, double *crit)
{
    stats_design_column cols[4] = {
        {.name = "pitcher_id", .type = STATS_DESIGN_TEXT, .text = (const char *const *)c->pitcher},
        {.name = "pitch_type", .type = STATS_DESIGN_TEXT, .text = c->type, .levels = pitch_types, .nlevels = 5},
        {.name = "trunk_lean_deg", .type = STATS_DESIGN_NUMERIC, .num = c->lean},
        {.name = "elbow_varus_moment_nm", .type = STATS_DESIGN_NUMERIC, .num = c->y}};
    stats_design_frame fr = {.n = c->n, .ncol = 4, .cols = cols};
    double best = INFINITY;
    for (int r = 0; r < reps; r++) {
        stats_lmm_fit *fit = NULL;
        stats_lmm_error e;
        double t0 = now();
        int s = stats_lmm_fit_formula(formula_text, &fr, NULL, &fit, &e);
        double t = now() - t0;
        if (s) {
            fprintf(stderr, "bench: fit: %s %s\n", stats_lmm_strerror(s), e.msg);
            stats_lmm_free(fit);
            return NAN;
        }
        *crit = stats_lmm_criterion(fit);
        stats_lmm_free(fit);
        best = fmin(best, t);
    }
    return best;
}

static double time_stage(sqlite3 *db, const char *table, const char *formula_text, int reps, double *crit)
{
    const char *lv[5] = {"FF", "SI", "SL", "CU", "CH"};
    fit_level_order lo = {.column = "pitch_type", .levels = lv, .nlevels = 5};
    fit_options o;
    fit_options_default(&o);
    o.orders = &lo;
    o.norders = 1;
    o.label = "bench";
    double best = INFINITY;
    for (int r = 0; r < reps; r++) {
        fit_result *res = NULL;
        pl_err err;
        double t0 = now();
        int s = fit_run(db, table, formula_text, &o, &res, &err);
        double t = now() - t0;
        if (s) {
            fprintf(stderr, "bench: stage: %s\n", err.msg);
            return NAN;
        }
        *crit = res->criterion;
        fit_result_free(res);
        best = fmin(best, t);
    }
    return best;
}

/* CPU time (user + system, from wait4) of `pitchlab fit` on table of the database at dbpath,
 * least of reps runs; NAN when the command cannot be run or fails. */
static double time_command(const char *bin, const char *dbpath, const char *table, const char *formula_text, int reps)
{
    double best = INFINITY;
    for (int r = 0; r < reps; r++) {
        pid_t pid = fork();
        if (pid < 0)
            return NAN;
        if (pid == 0) {
            int null = open("/dev/null", O_WRONLY);
            if (null >= 0) {
                dup2(null, 1);
                close(null);
            }
            execl(bin, bin, "fit", "--db", dbpath, "--view", table, "--formula", formula_text, "--levels",
                  "pitch_type=FF,SI,SL,CU,CH", "--name", "bench", (char *)NULL);
            _exit(127);
        }
        int status;
        struct rusage ru;
        if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            fprintf(stderr, "bench: %s fit failed (status %d)\n", bin, status);
            return NAN;
        }
        double t = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
                   1e-6 * (double)ru.ru_stime.tv_usec;
        best = fmin(best, t);
    }
    return best;
}

/* Is Rscript with lme4 and lmerTest usable?  As root, installs them when missing. */
static int have_r(void)
{
    const char *off = getenv("PITCHLAB_BENCH_NO_R");
    if (off && *off && strcmp(off, "0") != 0)
        return 0;
    const char *probe = "Rscript -e 'suppressMessages({library(lme4); library(lmerTest)})' >/dev/null 2>&1";
    if (system(probe) == 0)
        return 1;
    if (geteuid() != 0)
        return 0;
    printf("R with lme4/lmerTest missing: installing r-cran-lme4 r-cran-lmertest with apt-get (benchmark only)\n");
    fflush(stdout);
    if (system("apt-get update -qq >/dev/null 2>&1; DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "
               "r-cran-lme4 r-cran-lmertest >/dev/null 2>&1") != 0)
        return 0;
    return system(probe) == 0;
}

/* R's CPU times for both models on csv: lmer() alone and lmerTest's lmer() + summary(), best of
 * reps, the data read and its factors made before timing. */
static int time_r(const char *work, const char *csv, int reps, double t_lmer[2], double t_test[2], double crit[2])
{
    char script[512], out[512], cmd[2048];
    snprintf(script, sizeof script, "%s/bench_fit.R", work);
    snprintf(out, sizeof out, "%s/bench_fit.R.out", work);
    FILE *f = fopen(script, "w");
    if (!f)
        return -1;
    fprintf(f, "suppressMessages({library(lme4); library(lmerTest)})\n"
               "a <- commandArgs(TRUE); reps <- as.integer(a[2])\n"
               "d <- read.csv(a[1]); d$pitch_type <- factor(d$pitch_type, levels = c('FF','SI','SL','CU','CH'))\n"
               "d$pitcher_id <- factor(d$pitcher_id)\n"
               "fs <- list(%s, %s)\n"
               "for (f in fs) {\n"
               "  t1 <- Inf; t2 <- Inf\n"
               "  for (i in seq_len(reps)) {\n"
               "    cpu <- function(t) t[['user.self']] + t[['sys.self']]\n"
               "    t1 <- min(t1, cpu(system.time(m <- lme4::lmer(f, d))))\n"
               "    t2 <- min(t2, cpu(system.time(s <- summary(lmerTest::lmer(f, d)))))\n"
               "  }\n"
               "  cat(sprintf('%%.6f %%.6f %%.17g\\n', t1, t2, REMLcrit(m)))\n"
               "}\n",
            formulas[0], formulas[1]);
    fclose(f);
    snprintf(cmd, sizeof cmd, "Rscript '%s' '%s' %d > '%s' 2>/dev/null", script, csv, reps, out);
    if (system(cmd) != 0)
        return -1;
    f = fopen(out, "r");
    if (!f)
        return -1;
    int ok = 1;
    for (int m = 0; m < 2; m++)
        ok &= fscanf(f, "%lf %lf %lf", &t_lmer[m], &t_test[m], &crit[m]) == 3;
    fclose(f);
    return ok ? 0 : -1;
}

static int run(const char *name, const cohort *c, const char *csv, const char *work, const char *bin, int reps,
               int r_ok)
{
    char dbpath[512], table[32];
    snprintf(dbpath, sizeof dbpath, "%s/%s.db", work, name);
    snprintf(table, sizeof table, "cohort");
    remove(dbpath);
    sqlite3 *db;
    pl_err err;
    size_t nrows;
    if (db_open(dbpath, DB_OPEN_CREATE, &db, &err) || ingest_table_csv(db, table, csv, &nrows, &err)) {
        fprintf(stderr, "bench: %s: %s\n", name, err.msg);
        return 1;
    }
    printf("%s: %zu rows, CPU seconds (user + system), least of %d; load average %.2f\n", name, c->n, reps, load1());
    fflush(stdout);
    double rt_lmer[2] = {NAN, NAN}, rt_test[2] = {NAN, NAN}, rcrit[2] = {NAN, NAN}, tc[2];
    /* The command's repetitions before and after R's, so both see the machine's load of the
     * same minutes (it changes on a shared machine); each side keeps its least time. */
    for (int m = 0; m < 2; m++)
        tc[m] = time_command(bin, dbpath, table, formulas[m], reps);
    int have = r_ok && time_r(work, csv, reps, rt_lmer, rt_test, rcrit) == 0;
    for (int m = 0; m < 2; m++)
        tc[m] = fmin(tc[m], time_command(bin, dbpath, table, formulas[m], reps));
    if (r_ok && !have)
        printf("  (R ran but did not report times: see %s/bench_fit.R)\n", work);
    for (int m = 0; m < 2; m++) {
        double crit_fit = NAN, crit_stage = NAN;
        double tf = time_fitter(c, formulas[m], reps, &crit_fit);
        double ts = time_stage(db, table, formulas[m], reps, &crit_stage);
        printf("  %s\n", formulas[m]);
        printf("    pitchlab fitter %8.4f   stage (read, fit, df, tests, store) %8.4f   `pitchlab fit` command %8.4f   "
               "REML criterion %.10f\n",
               tf, ts, tc[m], crit_stage);
        if (have) {
            printf("    R lmer()        %8.4f   lmerTest lmer() + summary()         %8.4f   REML criterion %.10f\n",
                   rt_lmer[m], rt_test[m], rcrit[m]);
            printf("    ratio lmer() / `pitchlab fit` command %.1fx (target >= 10x at 633,500 rows); fitter vs lmer() %.1fx; "
                   "stage vs lmerTest %.1fx (the stage also does Type III, emmeans, Tukey, storing); criterion pitchlab - "
                   "lme4 = %+.2e\n",
                   rt_lmer[m] / tc[m], rt_lmer[m] / tf, rt_test[m] / ts, crit_stage - rcrit[m]);
        }
    }
    printf("  load average at the end %.2f\n", load1());
    if (!have && !r_ok)
        printf("  R with lme4 is absent or switched off (as root the bench installs r-cran-lme4 r-cran-lmertest): "
               "no ratio\n");
    db_close(db);
    return 0;
}

int main(int argc, char **argv)
{
    const char *work = argc > 1 ? argv[1] : "build/bench";
    const char *bin = argc > 2 ? argv[2] : "./pitchlab";
    mkdir(work, 0755);
    const char *shared = getenv("PITCHLAB_SHARED");
    char small_csv[512], big_csv[512];
    snprintf(small_csv, sizeof small_csv, "%s/data/stats/sim_cohort_6335.csv", shared && *shared ? shared : "../shared");
    snprintf(big_csv, sizeof big_csv, "%s/sim_cohort_x%d.csv", work, BENCH_BIG_FACTOR);
    int r_ok = have_r();
    int rc = 0;
    cohort small = {0}, big = {0};
    if (read_csv(&small, small_csv) == 0)
        rc |= run("cohort 6,335", &small, small_csv, work, bin, BENCH_SMALL_REPS, r_ok);
    else
        printf("cohort 6,335: %s not found, skipped\n", small_csv);
    if (generate(&big, 181 * BENCH_BIG_FACTOR, big_csv) == 0)
        rc |= run("cohort x100 (generated)", &big, big_csv, work, bin, BENCH_BIG_REPS, r_ok);
    else {
        fprintf(stderr, "bench: cannot write %s\n", big_csv);
        rc = 1;
    }
    cohort_free(&small);
    cohort_free(&big);
    return rc;
}
