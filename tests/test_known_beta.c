/* test_known_beta.c - one effect followed from C3D bytes to a fitted coefficient.
 *
 * A synthetic cohort (src/synth) is made with a designed effect: the curveball's trunk lean
 * target is 4 deg larger, and each pitch's maximal external rotation (MER) grows by 0.3 deg
 * per deg of its trunk lean at release (synth_options.design_*), on top of the generator's
 * per-pitcher MER and lean offsets (random pitcher effects) and the curveball's 1.5 deg less
 * external rotation.  Markers without noise or gaps; all right-handed.  The cohort goes the
 * way `pitchlab demo` takes it: C3D files -> import -> compute_kin -> `fit` of
 *   max_external_rotation_deg ~ pitch_type + trunk_lean_br_deg + (1 | pitcher)
 * on pitch_summary.  Checked:
 *   (1) the pitch-type effect, the lean slope and their SEs equal the same model fitted
 *       (fit_run, the same path) to the generator's true per-pitch values (GH axial rotation
 *       at its MER frame, trunk lean at its BR frame), to the kinematics' accuracy: the
 *       estimates within 0.25 SE and the SEs within 10 %;
 *   (2) the true-value fit recovers the designed values (+1.5 deg FF - CB, +0.3 deg/deg)
 *       within 2 SE;
 *   (3) over the pitch cycle (the pitch_cycle view, `pitchlab curve`), the curveballs' larger
 *       trunk lean is a positive supra-threshold cluster that runs to the end of the cycle,
 *       and the contrast at the last point is near the designed 4 deg (the lean has settled
 *       by MIR). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "compute/compute_kin.h"
#include "fit/fit_curve.h"
#include "base/db.h"
#include "fit/fit.h"
#include "ingest/ingest.h"
#include "synth/synth.h"
#include "testutil.h"

#define N_PITCHERS 14
#define PITCHES 3
#define DESIGN_CB_LEAN 4.0
#define DESIGN_SLOPE 0.3
#define DESIGN_FF_MINUS_CB 1.5 /* the generator's curveball: 1.5 deg less external rotation */
#define FORMULA "max_external_rotation_deg ~ pitch_type + trunk_lean_br_deg + (1 | pitcher)"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_known_beta");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static const fit_coef *coef(const fit_result *r, const char *term)
{
    for (size_t j = 0; j < r->p; j++)
        if (strcmp(r->inference[0].coef[j].term, term) == 0)
            return &r->inference[0].coef[j];
    fail_msg("no coefficient %s", term);
    return NULL;
}

static void test_known_beta(void **state)
{
    (void)state;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = N_PITCHERS;
    o.type_mask = (1u << SYNTH_FF) | (1u << SYNTH_CB);
    o.pitches = PITCHES;
    o.seed = 11;
    o.noise_m = 0;
    o.gap_probability = 0;
    o.left_fraction = 0;
    o.threads = 2;
    o.design_cb_lean_deg = DESIGN_CB_LEAN;
    o.design_mer_per_lean = DESIGN_SLOPE;
    synth_cohort *c;
    synth_error se;
    assert_int_equal(synth_cohort_alloc(&o, &c, &se), SYNTH_OK);
    char dir[300], path[400];
    snprintf(dir, sizeof dir, "%s/cohort", tmpdir);
    synth_summary sum;
    assert_int_equal(synth_cohort_write(c, dir, &sum, &se), SYNTH_OK);
    assert_int_equal(sum.pitch_trials, N_PITCHERS * 2 * PITCHES);

    /* The generator's true per-pitch values, as a table with the view's column names. */
    snprintf(path, sizeof path, "%s/truth.csv", tmpdir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "pitcher,pitch_type,max_external_rotation_deg,trunk_lean_br_deg\n");
    const double deg = 180.0 / M_PI;
    for (size_t p = 0; p < N_PITCHERS; p++)
        for (int type = SYNTH_FF; type <= SYNTH_CB; type++)
            for (size_t k = 1; k <= PITCHES; k++) {
                synth_trial *t;
                assert_int_equal(synth_trial_pitch(c, p, type, k, &t, &se), SYNTH_OK);
                const double *q = synth_trial_q(t);
                const synth_events *ev = synth_trial_events(t);
                double er = -q[ev->mer * SYNTH_NQ + SYNTH_Q_AXIAL] * deg;
                double lean = q[ev->br * SYNTH_NQ + SYNTH_Q_LEAN] * deg;
                /* The design holds only inside the generator's clamp of MER. */
                if (!(er > 150.1 && er < 178.9))
                    fail_msg("pitcher %zu type %d pitch %zu: true MER %.3f deg at the generator's clamp", p, type, k, er);
                fprintf(f, "%s,%s,%.9f,%.9f\n", synth_cohort_pitcher(c, p)->code, synth_pitch_type_code(type), er, lean);
                synth_trial_free(t);
            }
    assert_int_equal(fclose(f), 0);
    synth_cohort_free(c);

    sqlite3 *db;
    pl_err err;
    char dbp[400];
    snprintf(dbp, sizeof dbp, "%s/pitchlab.db", tmpdir);
    assert_int_equal(db_open(dbp, DB_OPEN_CREATE, &db, &err), PL_OK);
    size_t rows;
    assert_int_equal(ingest_table_csv(db, "truth", path, &rows, &err), PL_OK);
    assert_int_equal(rows, N_PITCHERS * 2 * PITCHES);
    snprintf(path, sizeof path, "%s/subjects.csv", dir);
    assert_int_equal(ingest_subjects_csv(db, path, &rows, &err), PL_OK);
    snprintf(path, sizeof path, "%s/trials.csv", dir);
    assert_int_equal(ingest_trials_csv(db, path, &rows, &err), PL_OK);
    FILE *devnull = fopen("/dev/null", "w");
    assert_non_null(devnull);
    ingest_options io = {.msg = devnull, .jobs = 2};
    ingest_stats ist;
    char *paths[] = {dir};
    assert_int_equal(ingest_c3d(db, paths, 1, &io, &ist, &err), PL_OK);
    compute_kin_options ko = {.jobs = 2, .msg = devnull};
    compute_kin_stats ks;
    assert_int_equal(compute_kin(db, &ko, &ks, &err), PL_OK);
    fclose(devnull);

    fit_result *pipe = NULL, *truth = NULL;
    if (fit_run(db, "pitch_summary", FORMULA, NULL, &pipe, &err))
        fail_msg("fit on pitch_summary: %s", err.msg);
    if (fit_run(db, "truth", FORMULA, NULL, &truth, &err))
        fail_msg("fit on the true values: %s", err.msg);
    assert_int_equal(pipe->n_used, N_PITCHERS * 2 * PITCHES);
    static const char *const terms[2] = {"pitch_typeFF", "trunk_lean_br_deg"};
    static const double designed[2] = {DESIGN_FF_MINUS_CB, DESIGN_SLOPE};
    for (int k = 0; k < 2; k++) {
        const fit_coef *a = coef(pipe, terms[k]), *b = coef(truth, terms[k]);
        print_message("%-18s pipeline %.5f (SE %.5f)  true values %.5f (SE %.5f)  designed %.3f\n", terms[k], a->estimate,
                      a->std_error, b->estimate, b->std_error, designed[k]);
        if (!(fabs(a->estimate - b->estimate) <= 0.25 * b->std_error))
            fail_msg("%s: pipeline %.6f vs true values %.6f (SE %.6f)", terms[k], a->estimate, b->estimate, b->std_error);
        if (!(fabs(a->std_error - b->std_error) <= 0.10 * b->std_error))
            fail_msg("%s: pipeline SE %.6f vs true values' SE %.6f", terms[k], a->std_error, b->std_error);
        if (!(fabs(b->estimate - designed[k]) <= 2 * b->std_error))
            fail_msg("%s: %.5f is not within 2 SE (%.5f) of the designed %.3f", terms[k], b->estimate, b->std_error,
                     designed[k]);
    }
    fit_result_free(pipe);
    fit_result_free(truth);

    fit_curve_result *cr = NULL;
    if (fit_curve_run(db, "pitch_cycle", "trunk_lean_deg", "~ pitch_type + (1 | pitcher)", "CB - FF", NULL, &cr, &err))
        fail_msg("curve on pitch_cycle: %s", err.msg);
    const stats_curve_result *cv = cr->res;
    assert_int_equal(cr->n_curves, N_PITCHERS * 2 * PITCHES);
    int late = 0;
    for (size_t k = 0; k < cv->nclusters; k++)
        late |= cv->clusters[k].sign > 0 && cv->clusters[k].end_pct == 100 && cv->clusters[k].p < 0.05;
    const stats_curve_point *last = &cv->points[cv->npoints - 1];
    print_message("trunk lean CB - FF at MIR %.3f deg (SE %.3f), %zu clusters, threshold %.3f\n", last->estimate, last->se,
                  cv->nclusters, cv->threshold_rft);
    assert_true(late);
    assert_true(fabs(last->estimate - DESIGN_CB_LEAN) < 3 * last->se + 0.5);
    fit_curve_result_free(cr);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_known_beta)};
    return cmocka_run_group_tests(tests, setup, teardown);
}
