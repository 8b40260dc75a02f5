/* bench_curve.c - `make bench`, curve statistics part.
 *
 * The pitching cohort of ../shared/data/stats/sim_cohort_6335.csv (181 pitchers x 35
 * pitches, 5 pitch types) with a 101-point curve per pitch (the pitch's elbow varus moment
 * times a half sine, plus a smooth per-pitch wobble, made here from a fixed stream):
 * 639,835 rows in one table.  Times `pitchlab curve` (fit_curve_run: reading, 101 fits with
 * Satterthwaite df, residuals, FWHM, RFT, storing) for
 *   y ~ pitch_type + (1 | pitcher_id), contrast SL - FF
 * against the reference measured in the same run: the same analysis as separate `fit` runs
 * (fit_run on a view of one point's rows), timed at BENCH_REF_POINTS points and scaled to
 * 101.  Target: the curve in under 2 s. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "fit/fit_curve.h"
#include "base/db.h"
#include "fit/fit.h"
#include "ingest/ingest.h"

#define BENCH_POINTS 101
#define BENCH_REF_POINTS 5

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t rng_state = 20251222u;
static double unif(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void) { return sqrt(-2 * log(unif())) * cos(6.283185307179586 * unif()); }

static int make_csv(const char *in, const char *out, size_t *rows)
{
    FILE *f = fopen(in, "r"), *g = f ? fopen(out, "w") : NULL;
    if (!f || !g) {
        if (f)
            fclose(f);
        return -1;
    }
    char line[512];
    size_t trial = 0;
    *rows = 0;
    fprintf(g, "trial_id,pct,pitcher_id,pitch_type,y\n");
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        fclose(g);
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        char id[32], type[8];
        int num;
        double lean, y;
        if (sscanf(line, "%31[^,],%7[^,],%d,%lf,%lf", id, type, &num, &lean, &y) != 5)
            break;
        trial++;
        double a = gauss(), b = gauss();
        for (int q = 0; q < BENCH_POINTS; q++, (*rows)++)
            fprintf(g, "%zu,%d,%s,%s,%.10g\n", trial, q, id, type,
                    y * sin(M_PI * q / 100.0) + 3 * a * cos(q / 15.0) + 2 * b * sin(q / 11.0));
    }
    fclose(f);
    return fclose(g) == 0 && trial > 0 ? 0 : -1;
}

int main(int argc, char **argv)
{
    const char *work = argc > 1 ? argv[1] : "build/bench";
    mkdir(work, 0755);
    const char *shared = getenv("PITCHLAB_SHARED");
    char in[512], csv[512], dbpath[512];
    snprintf(in, sizeof in, "%s/data/stats/sim_cohort_6335.csv", shared && *shared ? shared : "../shared");
    snprintf(csv, sizeof csv, "%s/curve_cohort.csv", work);
    snprintf(dbpath, sizeof dbpath, "%s/curve.db", work);
    size_t rows = 0;
    if (make_csv(in, csv, &rows)) {
        printf("curve: %s not found (or %s not writable), skipped\n", in, work);
        return 0;
    }
    remove(dbpath);
    sqlite3 *db;
    pl_err err;
    size_t n;
    if (db_open(dbpath, DB_OPEN_CREATE, &db, &err) || ingest_table_csv(db, "cohort_cycle", csv, &n, &err)) {
        fprintf(stderr, "bench_curve: %s\n", err.msg);
        return 1;
    }
    const char *rhs = "~ pitch_type + (1 | pitcher_id)";
    fit_curve_result *r = NULL;
    double best = INFINITY;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = now();
        if (fit_curve_run(db, "cohort_cycle", "y", rhs, "SL - FF", NULL, &r, &err)) {
            fprintf(stderr, "bench_curve: %s\n", err.msg);
            db_close(db);
            return 1;
        }
        best = fmin(best, now() - t0);
        if (rep < 2)
            fit_curve_result_free(r);
    }
    double ref = 0;
    for (int k = 0; k < BENCH_REF_POINTS; k++) {
        char sql[256];
        snprintf(sql, sizeof sql, "DROP VIEW IF EXISTS cohort_point; CREATE VIEW cohort_point AS SELECT * FROM cohort_cycle WHERE pct = %d",
                 k * 25);
        fit_result *fr = NULL;
        double t0 = now();
        if (db_exec(db, sql, "view", &err) || fit_run(db, "cohort_point", "y ~ pitch_type + (1 | pitcher_id)", NULL, &fr, &err)) {
            fprintf(stderr, "bench_curve: %s\n", err.msg);
            fit_curve_result_free(r);
            db_close(db);
            return 1;
        }
        ref += now() - t0;
        fit_result_free(fr);
    }
    ref *= (double)BENCH_POINTS / BENCH_REF_POINTS;
    printf("curve: %zu rows (%zu curves x %d points), best of 3\n", rows, r->n_curves, BENCH_POINTS);
    printf("  %s, contrast SL - FF: FWHM %.3g points, RFT threshold %.4g, %zu clusters\n", rhs, r->res->fwhm,
           r->res->threshold_rft, r->res->nclusters);
    printf("  pitchlab curve %8.3f s (target < 2 s)   101 separate fits (reference, %d timed) %8.3f s   ratio %.1fx faster\n",
           best, BENCH_REF_POINTS, ref, ref / best);
    fit_curve_result_free(r);
    db_close(db);
    return 0;
}
