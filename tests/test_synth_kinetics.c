/* test_synth_kinetics.c - the loads of the synthetic cohort (src/synth/synth.h)
 * against published Newtonian analyses of collegiate pitchers.
 *
 * A small cohort goes the way `pitchlab demo` takes it (synth -> import subjects, trials
 * and C3D -> compute_kin -> compute_dyn_run with both models), and the peak GH
 * internal-rotation net moment of the Newton-Euler model with the ball (the project's
 * "Newtonian pitching model", MODEL.md 4) over each pitch cycle is read back from the
 * moment_summary view.  The expected values are published ones, not this code's:
 *   - cohort mean within 60-100 N m: Fleisig et al. 1995 (Am J Sports Med 23:233) 67 N m;
 *     Fleisig et al. 2006 (Am J Sports Med 34:423) 84 +/- 13 (fastball), 81 +/- 14
 *     (curveball); Solomito et al. 2015 80.5 +/- 15.5 and 76.3 +/- 15.8; the dissertation's
 *     Table 21 83.5 +/- 18.4 and 79.4 +/- 17.6 (MODEL.md 9);
 *   - every pitch within 35-135 N m: the dissertation's mean +/- 2.6 SD of its pitchers;
 *   - the fastball's mean above the curveball's (all three studies above: p <= 0.01);
 * and the largest horizontal-adduction net moment of arm cocking (FC to MER), whose cohort
 * mean must fall within 70-110 N m (Fleisig et al. 1995: horizontal adduction torque in
 * arm cocking).
 * The joint loads of MODEL.md 4b on the fastballs: the elbow varus moment positive and
 * peaking between foot contact and release, varus at MER, and the shoulder compressive force
 * near its peak around ball release (Fleisig et al. 1995).
 * Before the trajectories were retimed the same cohort gave 110-215 N m
 * of internal-rotation moment, so the test can fail.  The horizontal-abduction and
 * abduction moments around release are not checked: they are still about twice the
 * published values (src/synth/synth.c, "Loads"). */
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
#include "ingest/ingest.h"
#include "synth/synth.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/pitchlab_test_synth_kinetics_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd);
}

static void test_published_ir_moment(void **state)
{
    (void)state;
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 4;
    o.type_mask = (1u << SYNTH_FF) | (1u << SYNTH_CB);
    o.pitches = 1;
    o.seed = 1;
    o.threads = 2;
    synth_cohort *c;
    synth_error se;
    assert_int_equal(synth_cohort_alloc(&o, &c, &se), SYNTH_OK);
    char dir[300], path[400];
    snprintf(dir, sizeof dir, "%s/cohort", tmpdir);
    synth_summary sum;
    assert_int_equal(synth_cohort_write(c, dir, &sum, &se), SYNTH_OK);
    assert_int_equal(sum.pitch_trials, 8);
    synth_cohort_free(c);

    sqlite3 *db;
    pl_err err;
    snprintf(path, sizeof path, "%s/pitchlab.db", tmpdir);
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    size_t rows;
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
    assert_int_equal(ist.imported, 12);
    compute_kin_options ko = {.jobs = 2, .msg = devnull};
    compute_kin_stats ks;
    assert_int_equal(compute_kin(db, &ko, &ks, &err), PL_OK);
    assert_int_equal(ks.computed, 12);
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .jobs = 2, .msg = devnull};
    compute_dyn_stats ds;
    assert_int_equal(compute_dyn_run(db, &dopt, &ds, &err), PL_OK);
    assert_int_equal(ds.failed, 0);
    assert_int_equal(ds.computed, 24);

    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT t.pitch_type, m.peak_gh_ir_net_nm FROM moment_summary m "
                                            "JOIN trial t ON t.id = m.trial_id WHERE m.model = 'newton' "
                                            "ORDER BY t.id",
                                        -1, &st, NULL),
                     SQLITE_OK);
    double all = 0, ff = 0, cb = 0;
    size_t n = 0, nff = 0, ncb = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        const char *type = (const char *)sqlite3_column_text(st, 0);
        double ir = sqlite3_column_double(st, 1);
        if (!(ir >= 35.0 && ir <= 135.0))
            fail_msg("%s pitch %zu: peak internal-rotation moment %.1f N m outside 35-135", type, n + 1, ir);
        all += ir;
        n++;
        if (!strcmp(type, "FF")) {
            ff += ir;
            nff++;
        } else if (!strcmp(type, "CB")) {
            cb += ir;
            ncb++;
        }
    }
    sqlite3_finalize(st);
    assert_int_equal(n, 8);
    assert_int_equal(nff, 4);
    assert_int_equal(ncb, 4);
    all /= (double)n;
    if (!(all >= 60.0 && all <= 100.0))
        fail_msg("cohort mean peak internal-rotation moment %.1f N m outside 60-100", all);
    if (!(ff / (double)nff > cb / (double)ncb))
        fail_msg("fastball mean %.1f N m not above curveball mean %.1f N m", ff / (double)nff, cb / (double)ncb);

    /* arm cocking: the cycle points from FC (0 %) up to MER's own percentage */
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT -min(c.gh_horizontal_abduction_net_nm), count(*) FROM cycle_moment c "
                                            "JOIN trial_event fc ON fc.trial_id = c.trial_id AND fc.event = 'FC' "
                                            "JOIN trial_event me ON me.trial_id = c.trial_id AND me.event = 'MER' "
                                            "JOIN trial_event mi ON mi.trial_id = c.trial_id AND mi.event = 'MIR' "
                                            "WHERE c.model = 'newton' AND c.pct <= 100.0 * (me.frame - fc.frame) / "
                                            "(mi.frame - fc.frame) GROUP BY c.trial_id ORDER BY c.trial_id",
                                        -1, &st, NULL),
                     SQLITE_OK);
    double hadd = 0;
    size_t nh = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        assert_true(sqlite3_column_int(st, 1) >= 40); /* MER falls past 40 % of the cycle */
        hadd += sqlite3_column_double(st, 0);
        nh++;
    }
    sqlite3_finalize(st);
    assert_int_equal(nh, 8);
    hadd /= (double)nh;
    if (!(hadd >= 70.0 && hadd <= 110.0))
        fail_msg("cohort mean peak cocking horizontal-adduction moment %.1f N m outside 70-110", hadd);

    /* Joint loads (MODEL.md 4b) of every fastball, Newton-Euler model with the ball: the
     * elbow varus moment's largest value over the pitch cycle (FC..MIR) is positive, falls
     * between FC and BR (arm cocking and acceleration) and the moment is varus at MER (late
     * cocking, where the valgus load is greatest: Fleisig et al. 1995, 64 N m); the shoulder
     * compressive force within 40 ms of BR reaches at least 85 % of its cycle peak (Fleisig
     * 1995: about 1,090 N, largest just after release, resisting distraction). */
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT t.id, fc.frame, mer.frame, br.frame, mir.frame, "
                                            "(SELECT e.elbow_moment_x_nm FROM event_load e WHERE e.trial_id = t.id "
                                            "AND e.model = 'newton' AND e.event = 'MER') "
                                            "FROM trial t JOIN trial_event fc ON fc.trial_id = t.id AND fc.event = 'FC' "
                                            "JOIN trial_event mer ON mer.trial_id = t.id AND mer.event = 'MER' "
                                            "JOIN trial_event br ON br.trial_id = t.id AND br.event = 'BR' "
                                            "JOIN trial_event mir ON mir.trial_id = t.id AND mir.event = 'MIR' "
                                            "WHERE t.pitch_type = 'FF' ORDER BY t.id",
                                        -1, &st, NULL),
                     SQLITE_OK);
    size_t nff_loads = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        const long long id = sqlite3_column_int64(st, 0);
        const size_t fc = (size_t)sqlite3_column_int64(st, 1), mer = (size_t)sqlite3_column_int64(st, 2);
        const size_t br = (size_t)sqlite3_column_int64(st, 3), mir = (size_t)sqlite3_column_int64(st, 4);
        const double varus_mer = sqlite3_column_double(st, 5);
        compute_dyn_columns *ec = NULL;
        assert_int_equal(compute_dyn_export_columns(db, id, "newton", &ec, &err), PL_OK);
        size_t cv = ec->ncol, cs = ec->ncol;
        for (size_t k = 0; k < ec->ncol; k++) {
            if (!strcmp(ec->names[k], "elbow_varus_moment_nm"))
                cv = k;
            if (!strcmp(ec->names[k], "shoulder_compressive_force_n"))
                cs = k;
        }
        assert_true(cv < ec->ncol && cs < ec->ncol);
        double vmax = -INFINITY, smax = -INFINITY, snear = -INFINITY;
        size_t vat = 0;
        const size_t near = 10; /* frames at 250 Hz: 40 ms */
        for (size_t i = fc; i <= mir; i++) {
            const double v = ec->values[i * ec->ncol + cv], f = ec->values[i * ec->ncol + cs];
            if (v > vmax) {
                vmax = v;
                vat = i;
            }
            smax = fmax(smax, f);
            if (i + near >= br && i <= br + near)
                snear = fmax(snear, f);
        }
        compute_dyn_columns_free(ec);
        if (!(vmax > 30.0 && vmax < 150.0 && vat >= fc && vat < br))
            fail_msg("fastball %lld: elbow varus peak %.1f N m at frame %zu (FC %zu, MER %zu, BR %zu)", id, vmax, vat,
                     fc, mer, br);
        if (!(varus_mer > 0))
            fail_msg("fastball %lld: elbow moment at MER %.1f N m is not varus", id, varus_mer);
        if (!(smax > 400.0 && smax < 1600.0 && snear >= 0.85 * smax))
            fail_msg("fastball %lld: shoulder compressive force peak %.0f N, within 40 ms of BR %.0f N", id, smax, snear);
        nff_loads++;
    }
    sqlite3_finalize(st);
    assert_int_equal(nff_loads, 4);
    db_close(db);
    fclose(devnull);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_published_ir_moment),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
