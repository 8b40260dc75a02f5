/* test_curve.c - curve statistics over the pitch cycle (src/stats/curve.c, src/fit/fit_curve.c).
 *
 * 1. At every point the curve's contrast equals what `fit` (fit_run) gives for a view of that
 *    point's rows: the pairwise contrast "CB - FF" (estimate, SE, Satterthwaite df, t, p).
 * 2. The smoothness is spm1d's estimator over the conditional residuals, computed here from
 *    fits of each point (stats_lmm_fit_formula, y - X beta - Z b); the RFT threshold and cluster p
 *    solve and evaluate the 1-D closed forms written out here (rft1d.h).
 * 1b. A formula without random effects equals fit's linear model at every point.
 * 2b. With no random effect and one curve per pitcher the model is spm1d's two-sample t
 *    test: the t curve (pooled variance), the FWHM of the residuals about the group means,
 *    the threshold and the cluster p are computed here by spm1d's formulas and compared.
 * 3. On simulated curves with no true effect (random pitcher curves, smooth residual fields)
 *    the family-wise false-positive rate of the RFT threshold over 1,000 simulations is
 *    5 % +/- 1.5 %; under AddressSanitizer (about 10x slower) 250 simulations with the band
 *    widened to 3 binomial SE (+/- 4.1 %).
 * 4. Permutation threshold: reproducible for a seed whatever the number of threads, near the
 *    RFT threshold, and a between-pitcher factor is permuted between pitchers.
 * 5. Stored rows equal the result; bad input is one clear error with nothing written.
 * 6. The report: Table 9 lists the run's clusters, and its t-curve and mean-curve figures
 *    are drawn.
 * 7. fit's reader (pooled text, arrays made on a column's first number or text): a grouping
 *    column holding numbers in some rows and text in others fits as the same column written
 *    as text throughout. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>

#include "fit/fit_curve.h"
#include "base/db.h"
#include "fit/fit.h"
#include "ingest/ingest.h"
#include "report.h"
#include "stats/curve.h"
#include "stats/lmm.h"
#include "testutil.h"

#if defined(__SANITIZE_ADDRESS__)
#define NSIM 250
#define FPR_TOL 0.041
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define NSIM 250
#define FPR_TOL 0.041
#endif
#endif
#ifndef NSIM
#define NSIM 1000
#define FPR_TOL 0.015
#endif

#define Q 101

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_curve");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

/* splitmix64 + Box-Muller. */
typedef struct rng {
    uint64_t s;
} rng;
static double unif(rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(rng *r) { return sqrt(-2 * log(unif(r))) * cos(2 * M_PI * unif(r)); }

/* Unit-variance smooth Gaussian noise of smoothness fwhm (rft1d.randn1d's construction). */
static void smooth(rng *r, double *out, double fwhm, double *work)
{
    double sd = fwhm / sqrt(8 * log(2.0));
    int pad = (int)ceil(4 * sd);
    double ss = 0, kern[256];
    assert_true(2 * pad + 1 <= 256);
    for (int i = 0; i <= 2 * pad; i++) {
        kern[i] = exp(-0.5 * (i - pad) * (i - pad) / (sd * sd));
        ss += kern[i] * kern[i];
    }
    for (int i = 0; i < Q + 2 * pad; i++)
        work[i] = gauss(r);
    for (int q = 0; q < Q; q++) {
        double s = 0;
        for (int i = 0; i <= 2 * pad; i++)
            s += kern[i] * work[q + i];
        out[q] = s / sqrt(ss);
    }
}

/* A cohort in memory: P pitchers x K curves (alternately FF and CB) x Q points. */
typedef struct cohort {
    size_t n, ncurves;
    double *y, *pct;
    const char **type, **pitcher;
    size_t *point, *curve;
    char (*names)[24];
} cohort;

static void cohort_free(cohort *c)
{
    free(c->y);
    free(c->pct);
    free((void *)c->type);
    free((void *)c->pitcher);
    free(c->point);
    free(c->curve);
    free(c->names);
}

static void cohort_make(cohort *c, rng *r, size_t P, size_t K, double effect, int between)
{
    c->ncurves = P * K;
    c->n = P * K * Q;
    c->y = malloc(c->n * sizeof *c->y);
    c->pct = malloc(Q * sizeof *c->pct);
    c->type = malloc(c->n * sizeof *c->type);
    c->pitcher = malloc(c->n * sizeof *c->pitcher);
    c->point = malloc(c->n * sizeof *c->point);
    c->curve = malloc(c->n * sizeof *c->curve);
    c->names = malloc(P * sizeof *c->names);
    assert_true(c->y && c->pct && c->type && c->pitcher && c->point && c->curve && c->names);
    double u[Q], e[Q], work[Q + 300];
    for (size_t q = 0; q < Q; q++)
        c->pct[q] = (double)q;
    size_t i = 0;
    for (size_t p = 0; p < P; p++) {
        snprintf(c->names[p], sizeof c->names[p], "P%02zu", p);
        smooth(r, u, 25, work);
        for (size_t k = 0; k < K; k++) {
            int cb = between ? (int)(p % 2) : (int)(k % 2);
            smooth(r, e, 12, work);
            for (size_t q = 0; q < Q; q++, i++) {
                c->y[i] = 40 * sin(M_PI * (double)q / 100) + 2.5 * u[q] + 1.7 * e[q] +
                          (cb ? effect * exp(-0.5 * ((double)q - 62) * ((double)q - 62) / 49) : 0);
                c->type[i] = cb ? "CB" : "FF";
                c->pitcher[i] = c->names[p];
                c->point[i] = q;
                c->curve[i] = p * K + k;
            }
        }
    }
}

static int run_leaf(const cohort *c, size_t nperm, uint64_t seed, size_t jobs, stats_curve_result **res, stats_curve_error *ce)
{
    stats_design_column cols[3] = {{.name = "y", .type = STATS_DESIGN_NUMERIC, .num = c->y},
                             {.name = "pitch_type", .type = STATS_DESIGN_TEXT, .text = c->type},
                             {.name = "pitcher", .type = STATS_DESIGN_TEXT, .text = c->pitcher}};
    stats_design_frame fr = {.n = c->n, .ncol = 3, .cols = cols};
    stats_curve_input in = {.formula = "y ~ pitch_type + (1 | pitcher)", .frame = &fr, .npoints = Q, .point = c->point,
                      .point_pct = c->pct, .ncurves = c->ncurves, .curve = c->curve, .factor = "pitch_type",
                      .level_a = "CB", .level_b = "FF", .alpha = 0.05, .two_tailed = 1, .nperm = nperm,
                      .seed = seed, .block = "pitcher", .jobs = jobs};
    return stats_curve_run(&in, res, ce);
}

static void write_csv(const cohort *c, const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "trial_id,pct,pitcher,pitch_type,y\n");
    for (size_t i = 0; i < c->n; i++)
        fprintf(f, "%zu,%g,%s,%s,%.17g\n", c->curve[i] + 101, c->pct[c->point[i]], c->pitcher[i], c->type[i], c->y[i]);
    assert_int_equal(fclose(f), 0);
}

static sqlite3 *db_with(const cohort *c, const char *name)
{
    char path[512], csv[512];
    snprintf(path, sizeof path, "%s/%s.db", tmpdir, name);
    snprintf(csv, sizeof csv, "%s/%s.csv", tmpdir, name);
    remove(path);
    write_csv(c, csv);
    sqlite3 *db = NULL;
    pl_err err;
    size_t n;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_int_equal(ingest_table_csv(db, "cyc", csv, &n, &err), PL_OK);
    assert_int_equal(n, c->n);
    return db;
}

static double rel(double a, double b) { return fabs(a - b) / fmax(1e-300, fmax(fabs(a), fabs(b))); }

/* 1 and 5: every point against fit_run on that point's rows; the stored rows. */
static void test_points_equal_fit(void **state)
{
    (void)state;
    rng r = {20251222};
    cohort c = {0};
    cohort_make(&c, &r, 9, 6, 3.1, 0);
    sqlite3 *db = db_with(&c, "points");
    fit_curve_options o;
    fit_curve_options_default(&o);
    fit_curve_result *res = NULL;
    pl_err err;
    int rc = fit_curve_run(db, "cyc", "y", "~ pitch_type + (1 | pitcher)", "CB - FF", &o, &res, &err);
    if (rc)
        fail_msg("curve_fit_run: %s", err.msg);
    assert_int_equal(res->res->npoints, Q);
    assert_int_equal(res->n_curves, 54);
    for (size_t q = 0; q < Q; q++) {
        char sql[256];
        snprintf(sql, sizeof sql, "DROP VIEW IF EXISTS cyc_q; CREATE VIEW cyc_q AS SELECT * FROM cyc WHERE pct = %zu", q);
        assert_int_equal(db_exec(db, sql, "view", &err), PL_OK);
        fit_result *fr = NULL;
        if (fit_run(db, "cyc_q", "y ~ pitch_type + (1 | pitcher)", NULL, &fr, &err))
            fail_msg("fit_run at %zu: %s", q, err.msg);
        const fit_contrast *ct = &fr->inference[0].pairwise[0].contrasts[0];
        const stats_curve_point *p = &res->res->points[q];
        assert_string_equal(ct->contrast, "CB - FF");
        if (rel(p->estimate, ct->estimate) > 1e-12 || rel(p->se, ct->std_error) > 1e-12 || rel(p->df, ct->df) > 1e-10 ||
            rel(p->t, ct->t_value) > 1e-12 || rel(p->p, ct->p_value) > 1e-9)
            fail_msg("point %zu: curve %.17g %.17g %.17g vs fit %.17g %.17g %.17g", q, p->estimate, p->se, p->df,
                     ct->estimate, ct->std_error, ct->df);
        assert_int_equal(p->n, fr->n_used);
        fit_result_free(fr);
    }
    /* Stored rows. */
    sqlite3_stmt *st;
    char sql[256];
    snprintf(sql, sizeof sql, "SELECT point, estimate, t_value, mean_a FROM curve_point WHERE curve_id = %lld ORDER BY point",
             res->id);
    assert_int_equal(db_prepare(db, sql, &st, &err), PL_OK);
    size_t k = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        assert_int_equal(sqlite3_column_int(st, 0), (int)k);
        assert_true(sqlite3_column_double(st, 1) == res->res->points[k].estimate);
        assert_true(sqlite3_column_double(st, 2) == res->res->points[k].t);
        assert_true(sqlite3_column_double(st, 3) == res->res->points[k].mean_a);
        k++;
    }
    sqlite3_finalize(st);
    assert_int_equal(k, Q);
    snprintf(sql, sizeof sql, "SELECT count(*), min(start_pct) FROM curve_cluster WHERE curve_id = %lld", res->id);
    assert_int_equal(db_prepare(db, sql, &st, &err), PL_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(st, 0), (int)res->res->nclusters);
    sqlite3_finalize(st);
    /* The designed bump around 62 % is found. */
    assert_true(res->res->nclusters >= 1);
    int found = 0;
    for (size_t j = 0; j < res->res->nclusters; j++)
        found |= res->res->clusters[j].start_pct < 62 && res->res->clusters[j].end_pct > 62 && res->res->clusters[j].sign > 0;
    assert_true(found);
    /* Group means of CB at point 10: summed here. */
    double s = 0;
    size_t m = 0;
    for (size_t i = 0; i < c.n; i++)
        if (c.point[i] == 10 && strcmp(c.type[i], "CB") == 0) {
            s += c.y[i];
            m++;
        }
    assert_true(rel(res->res->points[10].mean_a, s / (double)m) < 1e-12);
    sbuf b;
    sbuf_init(&b);
    fit_curve_result_json(res, &b);
    assert_false(sbuf_failed(&b));
    assert_non_null(strstr(sbuf_str(&b), "\"threshold_rft\":"));
    assert_non_null(strstr(sbuf_str(&b), "\"threshold_perm\":null"));
    sbuf_free(&b);
    fit_curve_result_free(res);
    db_close(db);
    cohort_free(&c);
}

/* 1b: a formula without random effects: each point equals fit_run's linear model there. */
static void test_points_equal_fit_lm(void **state)
{
    (void)state;
    rng r = {626};
    cohort c = {0};
    cohort_make(&c, &r, 14, 1, 2.0, 1);
    sqlite3 *db = db_with(&c, "points_lm");
    fit_curve_result *res = NULL;
    pl_err err;
    if (fit_curve_run(db, "cyc", "y", "~ pitch_type", "CB - FF", NULL, &res, &err))
        fail_msg("curve_fit_run: %s", err.msg);
    for (size_t q = 0; q < Q; q += 7) {
        char sql[256];
        snprintf(sql, sizeof sql, "DROP VIEW IF EXISTS cyc_q; CREATE VIEW cyc_q AS SELECT * FROM cyc WHERE pct = %zu", q);
        assert_int_equal(db_exec(db, sql, "view", &err), PL_OK);
        fit_result *fr = NULL;
        if (fit_run(db, "cyc_q", "y ~ pitch_type", NULL, &fr, &err))
            fail_msg("fit_run at %zu: %s", q, err.msg);
        const fit_coef *k = &fr->inference[0].coef[1]; /* pitch_typeFF: FF - CB */
        const stats_curve_point *p = &res->res->points[q];
        assert_string_equal(k->term, "pitch_typeFF");
        if (rel(p->estimate, -k->estimate) > 1e-10 || rel(p->se, k->std_error) > 1e-10 || rel(p->df, k->df) > 1e-12 ||
            rel(p->t, -k->t_value) > 1e-10 || rel(p->p, k->p_value) > 1e-8)
            fail_msg("point %zu: curve %.17g %.17g %.17g vs lm %.17g %.17g %.17g", q, p->estimate, p->se, p->df,
                     k->estimate, k->std_error, k->df);
        fit_result_free(fr);
    }
    fit_curve_result_free(res);
    db_close(db);
    cohort_free(&c);
}

/* 2: FWHM from conditional residuals computed here, RFT closed forms. */
static void test_smoothness_and_rft(void **state)
{
    (void)state;
    rng r = {4242};
    cohort c = {0};
    cohort_make(&c, &r, 8, 4, 4.0, 0);
    stats_curve_result *res = NULL;
    stats_curve_error ce;
    if (run_leaf(&c, 0, 1, 1, &res, &ce))
        fail_msg("curve_run: %s", ce.msg);
    /* Residual curves: one fit per point, rows of the point in order. */
    double *R = malloc(c.ncurves * Q * sizeof *R);
    assert_non_null(R);
    size_t m = c.ncurves;
    double *y = malloc(m * sizeof *y);
    const char **ty = malloc(m * sizeof *ty), **pi = malloc(m * sizeof *pi);
    for (size_t q = 0; q < Q; q++) {
        size_t k = 0;
        for (size_t i = 0; i < c.n; i++)
            if (c.point[i] == q) {
                y[k] = c.y[i];
                ty[k] = c.type[i];
                pi[k] = c.pitcher[i];
                k++;
            }
        stats_design_column cols[3] = {{.name = "y", .type = STATS_DESIGN_NUMERIC, .num = y},
                                 {.name = "pitch_type", .type = STATS_DESIGN_TEXT, .text = ty},
                                 {.name = "pitcher", .type = STATS_DESIGN_TEXT, .text = pi}};
        stats_design_frame fr = {.n = m, .ncol = 3, .cols = cols};
        stats_lmm_fit *fit = NULL;
        assert_int_equal(stats_lmm_fit_formula("y ~ pitch_type + (1 | pitcher)", &fr, NULL, &fit, NULL), STATS_LMM_OK);
        const double *beta = stats_lmm_beta(fit);
        for (size_t j = 0; j < m; j++) {
            double b;
            assert_int_equal(stats_lmm_ranef(fit, 0, stats_lmm_re_index(fit, 0)[j], 0, &b, NULL), STATS_LMM_OK);
            double fitted = beta[0] + (strcmp(ty[j], "FF") == 0 ? beta[1] : 0) + b;
            R[j * Q + q] = y[j] - fitted;
        }
        stats_lmm_free(fit);
    }
    double sum = 0;
    for (size_t q = 0; q < Q; q++) {
        double ssq = 0, dsq = 0;
        for (size_t j = 0; j < m; j++) {
            const double *cv = R + j * Q;
            double d = q == 0 ? cv[1] - cv[0] : q == Q - 1 ? cv[q] - cv[q - 1] : (cv[q + 1] - cv[q - 1]) / 2;
            ssq += cv[q] * cv[q];
            dsq += d * d;
        }
        sum += sqrt(dsq / ssq / (4 * log(2.0)));
    }
    double fwhm = Q / sum;
    assert_true(rel(res->fwhm, fwhm) < 1e-9);
    assert_true(res->fwhm > 7 && res->fwhm < 18); /* the residual fields were made with FWHM 12 */
    free(R);
    free(y);
    free((void *)ty);
    free((void *)pi);
    /* Threshold: 1 - exp(-E[EC]) = alpha / 2 at the smallest df. */
    double v = INFINITY;
    for (size_t q = 0; q < Q; q++)
        v = fmin(v, res->points[q].df);
    assert_true(res->df_rft == v);
    double u = res->threshold_rft;
    double r1 = sqrt(4 * log(2.0)) / (2 * M_PI) * pow(1 + u * u / v, -(v - 1) / 2);
    double ec = gsl_cdf_tdist_Q(u, v) + (Q - 1) / fwhm * r1;
    assert_true(fabs(1 - exp(-ec) - 0.025) < 1e-9);
    /* Cluster p: Friston's extent probability at the threshold, doubled for two tails. */
    assert_true(res->nclusters >= 1);
    for (size_t k = 0; k < res->nclusters; k++) {
        const stats_curve_cluster *cl = &res->clusters[k];
        double h = cl->height, kr = cl->extent_pct / fwhm;
        double rr1 = sqrt(4 * log(2.0)) / (2 * M_PI) * pow(1 + h * h / v, -(v - 1) / 2), rr0 = gsl_cdf_tdist_Q(h, v);
        double ech = rr0 + (Q - 1) / fwhm * rr1, beta = pow(tgamma(1.5) * rr1 / rr0, 2);
        double p = fmin(1, 2 * (1 - exp(-ech * exp(-beta * kr * kr))));
        assert_true(fabs(cl->p - p) < 1e-12);
        assert_true(cl->extent_pct == cl->end_pct - cl->start_pct || cl->start_pct == cl->end_pct);
    }
    stats_curve_result_free(res);
    cohort_free(&c);
}

/* E[EC] of a t field with v df over Q nodes of smoothness w (spm1d's rft1d, n = 1). */
static double ec_t(double u, double v, double w)
{
    return gsl_cdf_tdist_Q(u, v) + (Q - 1) / w * sqrt(4 * log(2.0)) / (2 * M_PI) * pow(1 + u * u / v, -(v - 1) / 2);
}

/* 2b: spm1d's ttest2 written out. */
static void test_two_sample_spm1d(void **state)
{
    (void)state;
    rng r = {8080};
    cohort c = {0};
    cohort_make(&c, &r, 18, 1, 0, 1); /* 18 pitchers, one curve each, FF / CB by pitcher */
    for (size_t i = 0; i < c.n; i++)  /* a bump on the curveballs around 62 % */
        if (strcmp(c.type[i], "CB") == 0)
            c.y[i] += 4.5 * exp(-0.5 * ((double)c.point[i] - 62) * ((double)c.point[i] - 62) / 36);
    stats_design_column cols[2] = {{.name = "y", .type = STATS_DESIGN_NUMERIC, .num = c.y},
                             {.name = "pitch_type", .type = STATS_DESIGN_TEXT, .text = c.type}};
    stats_design_frame fr = {.n = c.n, .ncol = 2, .cols = cols};
    stats_curve_input in = {.formula = "y ~ pitch_type", .frame = &fr, .npoints = Q, .point = c.point, .point_pct = c.pct,
                      .ncurves = c.ncurves, .curve = c.curve, .factor = "pitch_type", .level_a = "CB", .level_b = "FF",
                      .alpha = 0.05, .two_tailed = 1};
    stats_curve_result *res = NULL;
    stats_curve_error ce;
    if (stats_curve_run(&in, &res, &ce))
        fail_msg("curve_run: %s", ce.msg);
    /* Two-sample t with pooled variance, residuals about the group means. */
    double R[18 * Q], t[Q];
    for (size_t q = 0; q < Q; q++) {
        double s[2] = {0, 0}, ss[2] = {0, 0};
        size_t n[2] = {0, 0};
        for (size_t i = 0; i < c.n; i++)
            if (c.point[i] == q) {
                int g = strcmp(c.type[i], "CB") == 0;
                s[g] += c.y[i];
                n[g]++;
            }
        double m0 = s[0] / (double)n[0], m1 = s[1] / (double)n[1];
        for (size_t i = 0; i < c.n; i++)
            if (c.point[i] == q) {
                int g = strcmp(c.type[i], "CB") == 0;
                double e = c.y[i] - (g ? m1 : m0);
                ss[g] += e * e;
                R[c.curve[i] * Q + q] = e;
            }
        double sp2 = (ss[0] + ss[1]) / (double)(n[0] + n[1] - 2);
        t[q] = (m1 - m0) / sqrt(sp2 * (1.0 / (double)n[0] + 1.0 / (double)n[1]));
        if (!(fabs(res->points[q].t - t[q]) < 1e-9 * fmax(1, fabs(t[q]))))
            fail_msg("point %zu: t %.15g vs two-sample t %.15g", q, res->points[q].t, t[q]);
        assert_true(res->points[q].df == 16);
    }
    double sum = 0;
    for (size_t q = 0; q < Q; q++) {
        double ssq = 0, dsq = 0;
        for (size_t j = 0; j < 18; j++) {
            const double *cv = R + j * Q;
            double d = q == 0 ? cv[1] - cv[0] : q == Q - 1 ? cv[q] - cv[q - 1] : (cv[q + 1] - cv[q - 1]) / 2;
            ssq += cv[q] * cv[q];
            dsq += d * d;
        }
        sum += sqrt(dsq / ssq / (4 * log(2.0)));
    }
    double w = Q / sum;
    assert_true(fabs(res->fwhm - w) < 1e-9 * w);
    /* Threshold: bisection on 1 - exp(-E[EC]) = alpha / 2, here. */
    double lo = 1, hi = 10;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (1 - exp(-ec_t(mid, 16, w)) > 0.025)
            lo = mid;
        else
            hi = mid;
    }
    assert_true(fabs(res->threshold_rft - 0.5 * (lo + hi)) < 1e-9);
    /* Clusters of |t| above it, interpolated, with spm1d's cluster p doubled. */
    double u = res->threshold_rft;
    size_t k = 0;
    for (size_t q = 0; q < Q; q++) {
        if (!(t[q] >= u) || (q > 0 && t[q - 1] >= u))
            continue;
        size_t e = q;
        while (e + 1 < Q && t[e + 1] >= u)
            e++;
        double x0 = q > 0 ? (double)q - (t[q] - u) / (t[q] - t[q - 1]) : 0;
        double x1 = e < Q - 1 ? (double)e + (t[e] - u) / (t[e] - t[e + 1]) : (double)(Q - 1);
        double kr = (x1 - x0) / w, r0 = gsl_cdf_tdist_Q(u, 16);
        double r1 = sqrt(4 * log(2.0)) / (2 * M_PI) * pow(1 + u * u / 16, -7.5);
        double p = fmin(1, 2 * (1 - exp(-ec_t(u, 16, w) * exp(-pow(tgamma(1.5) * r1 / r0, 2) * kr * kr))));
        assert_true(k < res->nclusters);
        assert_true(fabs(res->clusters[k].start_pct - x0) < 1e-9 && fabs(res->clusters[k].end_pct - x1) < 1e-9);
        assert_true(fabs(res->clusters[k].p - p) < 1e-12);
        print_message("two-sample: cluster %.2f-%.2f %%, p %.4g (threshold %.4f, FWHM %.3f)\n", x0, x1, p, u, w);
        k++;
    }
    assert_int_equal(k, res->nclusters);
    assert_true(k >= 1);
    stats_curve_result_free(res);
    cohort_free(&c);
}

/* 3: family-wise false-positive rate under the null. */
static void test_false_positive_rate(void **state)
{
    (void)state;
    rng r = {99991};
    size_t hits = 0;
    for (size_t s = 0; s < NSIM; s++) {
        cohort c = {0};
        cohort_make(&c, &r, 8, 4, 0, 0);
        stats_curve_result *res = NULL;
        stats_curve_error ce;
        if (run_leaf(&c, 0, 1, 1, &res, &ce))
            fail_msg("simulation %zu: %s", s, ce.msg);
        hits += res->nclusters > 0;
        stats_curve_result_free(res);
        cohort_free(&c);
    }
    double rate = (double)hits / NSIM;
    print_message("null curves: family-wise false-positive rate %.4f of %d simulations\n", rate, NSIM);
    assert_true(fabs(rate - 0.05) <= FPR_TOL);
}

/* 4: permutations. */
static void test_permutation(void **state)
{
    (void)state;
    rng r = {777};
    cohort c = {0};
    cohort_make(&c, &r, 8, 4, 0, 0);
    stats_curve_result *a = NULL, *b = NULL;
    stats_curve_error ce;
    assert_int_equal(run_leaf(&c, 200, 5, 1, &a, &ce), STATS_CURVE_OK);
    assert_int_equal(run_leaf(&c, 200, 5, 2, &b, &ce), STATS_CURVE_OK); /* two threads: the same permutations */
    assert_int_equal(a->nperm, 200);
    assert_true(a->threshold_perm == b->threshold_perm);
    print_message("within pitchers: RFT %.4f, permutation %.4f\n", a->threshold_rft, a->threshold_perm);
    assert_true(a->threshold_perm > 2 && a->threshold_perm < 1.3 * a->threshold_rft);
    stats_curve_result_free(a);
    stats_curve_result_free(b);
    cohort_free(&c);
    /* A between-pitcher factor: pitchers swap labels; the maximum is still near RFT's. */
    cohort_make(&c, &r, 12, 3, 0, 1);
    assert_int_equal(run_leaf(&c, 150, 9, 3, &a, &ce), STATS_CURVE_OK);
    print_message("between pitchers: RFT %.4f, permutation %.4f\n", a->threshold_rft, a->threshold_perm);
    assert_true(a->threshold_perm > 1.5 && a->threshold_perm < 1.5 * a->threshold_rft);
    stats_curve_result_free(a);
    cohort_free(&c);
    /* With an effect: its cluster above the permutation threshold, with the cluster-extent
     * p of 100 permutations no smaller than 1/100. */
    cohort_make(&c, &r, 8, 4, 3.0, 0);
    assert_int_equal(run_leaf(&c, 100, 4, 2, &a, &ce), STATS_CURVE_OK);
    int found = 0;
    for (size_t k = 0; k < a->nclusters_perm; k++) {
        const stats_curve_cluster *cl = &a->clusters_perm[k];
        assert_true(cl->p >= 0.01 && cl->p <= 1 && isnan(cl->extent_resels));
        /* inside the cluster the curve is above the threshold */
        for (size_t q = (size_t)ceil(cl->start_pct); (double)q <= cl->end_pct; q++)
            assert_true(cl->sign * a->points[q].t >= a->threshold_perm);
        if (cl->sign > 0 && cl->start_pct < 62 && cl->end_pct > 62) {
            found = 1;
            print_message("with an effect: permutation cluster %.1f-%.1f %%, p %.3f (RFT p of the cluster there %.3g)\n",
                          cl->start_pct, cl->end_pct, cl->p, a->nclusters ? a->clusters[0].p : NAN);
            assert_true(cl->p <= 0.05);
        }
    }
    assert_true(found);
    stats_curve_result_free(a);
    cohort_free(&c);
}

static void expect_error(sqlite3 *db, const char *view, const char *outcome, const char *rhs, const char *contrast,
                         int code, const char *needle)
{
    fit_curve_result *res = NULL;
    pl_err err;
    pl_clear(&err);
    int rc = fit_curve_run(db, view, outcome, rhs, contrast, NULL, &res, &err);
    if (rc != code || !strstr(err.msg, needle))
        fail_msg("%s / %s: got %d \"%s\", expected %d containing \"%s\"", rhs, contrast, rc, err.msg, code, needle);
    assert_null(res);
}

/* A NULL outcome drops its row (as fit does); that trial leaves the FWHM, not the fits. */
static void test_null_rows(void **state)
{
    (void)state;
    rng r = {31};
    cohort c = {0};
    cohort_make(&c, &r, 6, 4, 0, 0);
    sqlite3 *db = db_with(&c, "nulls");
    pl_err err;
    assert_int_equal(db_exec(db, "UPDATE cyc SET y = NULL WHERE trial_id = 103 AND pct = 40", "null", &err), PL_OK);
    fit_curve_result *res = NULL;
    if (fit_curve_run(db, "cyc", "y", "~ pitch_type + (1 | pitcher)", "CB - FF", NULL, &res, &err))
        fail_msg("curve_fit_run: %s", err.msg);
    assert_int_equal(res->n_dropped, 1);
    assert_int_equal(res->n_curves, 24);
    assert_int_equal(res->res->points[40].n, 23);
    assert_int_equal(res->res->points[41].n, 24);
    assert_int_equal(res->res->ncurves_fwhm, 23);
    fit_curve_result_free(res);
    db_close(db);
    cohort_free(&c);
}

static void test_errors(void **state)
{
    (void)state;
    rng r = {3};
    cohort c = {0};
    cohort_make(&c, &r, 4, 2, 0, 0);
    sqlite3 *db = db_with(&c, "errors");
    pl_err err;
    const char *f = "~ pitch_type + (1 | pitcher)";
    expect_error(db, "nope", "y", f, "CB - FF", PL_ENOTFOUND, "no view or table named nope");
    expect_error(db, "cyc", "z", f, "CB - FF", PL_ENOTFOUND, "cyc has no column z");
    expect_error(db, "cyc", "y", "pitch_type", "CB - FF", PL_EUSAGE, "right-hand side");
    expect_error(db, "cyc", "y", "~ pitch_type + (1 | ", "CB - FF", PL_EUSAGE, "at position");
    expect_error(db, "cyc", "y", f, "CB", PL_EUSAGE, "--contrast takes");
    expect_error(db, "cyc", "y", f, "CB - SL", PL_EUSAGE, "has both levels CB and SL");
    assert_int_equal(db_exec(db, "CREATE VIEW nopct AS SELECT trial_id, pitcher, pitch_type, y FROM cyc", "v", &err), PL_OK);
    expect_error(db, "nopct", "y", f, "CB - FF", PL_ENOTFOUND, "needs trial_id and pct");
    assert_int_equal(db_exec(db, "CREATE VIEW mixed AS SELECT trial_id % 3 AS trial_id, pct, pitcher, pitch_type, y FROM cyc",
                             "v", &err), PL_OK);
    expect_error(db, "mixed", "y", f, "CB - FF", PL_EDATA, "more than one level");
    assert_int_equal(db_exec(db, "CREATE VIEW empty AS SELECT * FROM cyc WHERE 0", "v", &err), PL_OK);
    expect_error(db, "empty", "y", f, "CB - FF", PL_EDATA, "has no rows");
    sqlite3_stmt *st;
    assert_int_equal(db_prepare(db, "SELECT count(*) FROM curve", &st, &err), PL_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(st, 0), 0);
    sqlite3_finalize(st);
    for (int s = 0; s < STATS_CURVE_STATUS_COUNT; s++)
        assert_true(strlen(stats_curve_strerror(s)) > 1);
    db_close(db);
    cohort_free(&c);
}

static void test_report(void **state)
{
    (void)state;
    rng r = {515};
    cohort c = {0};
    cohort_make(&c, &r, 6, 4, 4.0, 0);
    sqlite3 *db = db_with(&c, "report");
    fit_curve_options o;
    fit_curve_options_default(&o);
    o.nperm = 20;
    fit_curve_result *res = NULL;
    pl_err err;
    if (fit_curve_run(db, "cyc", "y", "~ pitch_type + (1 | pitcher)", "CB - FF", &o, &res, &err))
        fail_msg("curve_fit_run: %s", err.msg);
    char dir[400], path[500];
    snprintf(dir, sizeof dir, "%s/report", tmpdir);
    FILE *devnull = fopen("/dev/null", "w");
    assert_non_null(devnull);
    report_options ro = {.out_dir = dir, .msg = devnull};
    report_stats st;
    assert_int_equal(report_write(db, &ro, &st, &err), PL_OK);
    fclose(devnull);
    const char *fig[2] = {"t", "means"};
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/figures/curve_%lld_%s.svg", dir, res->id, fig[k]);
        FILE *f = fopen(path, "r");
        if (!f)
            fail_msg("no figure %s", path);
        fclose(f);
    }
    snprintf(path, sizeof path, "%s/report.md", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[4096];
    int table = 0, row = 0;
    while (fgets(line, sizeof line, f)) {
        table |= strstr(line, "Table 9. Curve statistics over the pitch cycle") != NULL;
        row |= table && strncmp(line, "| 1 | y | CB - FF | 101 | 24 |", 30) == 0;
    }
    fclose(f);
    assert_true(table && row);
    fit_curve_result_free(res);
    db_close(db);
    cohort_free(&c);
}

static void test_fit_mixed_column(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/mixed.db", tmpdir);
    remove(path);
    sqlite3 *db = NULL;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    assert_int_equal(db_exec(db, "CREATE TABLE mix (y REAL, x REAL, g); CREATE TABLE txt (y REAL, x REAL, g TEXT)", "t", &err),
                     PL_OK);
    rng r = {12};
    sqlite3_stmt *a, *b;
    assert_int_equal(db_prepare(db, "INSERT INTO mix VALUES (?1, ?2, ?3)", &a, &err), PL_OK);
    assert_int_equal(db_prepare(db, "INSERT INTO txt VALUES (?1, ?2, ?3)", &b, &err), PL_OK);
    for (int i = 0; i < 60; i++) {
        int grp = i % 6;
        double x = gauss(&r), y = 1.7 * x + 0.9 * grp + gauss(&r);
        char lab[8];
        /* groups 0, 2, 4 as the numbers 10, 12, 14 (first row a number), the others as text */
        snprintf(lab, sizeof lab, grp % 2 ? "P%d" : "%d", grp % 2 ? grp : 10 + grp);
        for (int k = 0; k < 2; k++) {
            sqlite3_stmt *st = k ? b : a;
            sqlite3_bind_double(st, 1, y);
            sqlite3_bind_double(st, 2, x);
            if (k || grp % 2)
                sqlite3_bind_text(st, 3, lab, -1, SQLITE_TRANSIENT);
            else
                sqlite3_bind_int(st, 3, 10 + grp);
            assert_int_equal(sqlite3_step(st), SQLITE_DONE);
            sqlite3_reset(st);
        }
    }
    sqlite3_finalize(a);
    sqlite3_finalize(b);
    fit_result *m = NULL, *t = NULL;
    if (fit_run(db, "mix", "y ~ x + (1 | g)", NULL, &m, &err) || fit_run(db, "txt", "y ~ x + (1 | g)", NULL, &t, &err))
        fail_msg("fit: %s", err.msg);
    assert_int_equal(m->groups[0].nlevels, 6);
    assert_true(m->criterion == t->criterion);
    assert_true(m->inference[0].coef[1].estimate == t->inference[0].coef[1].estimate);
    fit_result_free(m);
    fit_result_free(t);
    db_close(db);
}

int main(void)
{
    gsl_set_error_handler_off(); /* as main.c: the modules report GSL's failures themselves */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_points_equal_fit), cmocka_unit_test(test_smoothness_and_rft),
        cmocka_unit_test(test_two_sample_spm1d),   cmocka_unit_test(test_points_equal_fit_lm),
        cmocka_unit_test(test_false_positive_rate), cmocka_unit_test(test_permutation),
        cmocka_unit_test(test_null_rows),         cmocka_unit_test(test_errors),
        cmocka_unit_test(test_report),            cmocka_unit_test(test_fit_mixed_column),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
