/* cmd_demo.c - `pitchlab demo --dir DIR`: the whole pipeline on a cohort pitchlab
 * synthesises itself.  In DIR: synthesise the dissertation's design (33 pitchers, fastball
 * and curveball, 3 pitches each, with EMG; --full: 181 pitchers, five pitch types, seven
 * pitches), import subjects, trials and C3D files, compute kinematics and both dynamics
 * models, run the report's study plan (fit_plan.h), a forward simulation and the EMG
 * comparison of a few trials (so that every table has rows), write the report, print its
 * main tables and the report's path.  Each step is the same code the separate commands run. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cmd/cli.h"
#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/db.h"
#include "explore/explore.h"
#include "fit/fit_plan.h"
#include "ingest/ingest.h"
#include "base/progress.h"
#include "report.h"
#include "synth/synth.h"

static int synth_step(cmd_cli_ctx *ctx, const char *dir, int full, pl_err *err)
{
    synth_options o;
    synth_options_default(&o);
    o.emg = 1;
    synth_error se;
    if (full) {
        o.n_pitchers = 181;
        o.pitches = 7;
        if (synth_pitch_types_parse("FF,CB,SL,CH,CT", &o.type_mask, &se) != SYNTH_OK)
            return pl_fail(err, PL_EUSAGE, "%s", se.message);
    } else {
        o.n_pitchers = 33;
        o.pitches = 3;
        if (synth_pitch_types_parse("FF,CB", &o.type_mask, &se) != SYNTH_OK)
            return pl_fail(err, PL_EUSAGE, "%s", se.message);
    }
    synth_cohort *c;
    if (synth_cohort_alloc(&o, &c, &se) != SYNTH_OK)
        return pl_fail(err, PL_EUSAGE, "%s", se.message);
    synth_summary sum;
    int rc = synth_cohort_write(c, dir, &sum, &se) == SYNTH_OK ? PL_OK : pl_fail(err, PL_EIO, "%s", se.message);
    if (!rc)
        fprintf(ctx->out, "1/7 synthesised %zu pitchers: %zu pitches and %zu model trials in %s\n", sum.pitchers,
                sum.pitch_trials, sum.model_trials, dir);
    synth_cohort_free(c);
    return rc;
}

static int import_step(cmd_cli_ctx *ctx, sqlite3 *db, const char *dir, pl_err *err)
{
    char csv[4096];
    size_t n;
    snprintf(csv, sizeof csv, "%s/subjects.csv", dir);
    int rc = ingest_subjects_csv(db, csv, &n, err);
    if (!rc) {
        snprintf(csv, sizeof csv, "%s/trials.csv", dir);
        rc = ingest_trials_csv(db, csv, &n, err);
    }
    if (rc)
        return rc;
    ingest_options o = {.msg = ctx->msg, .progress = 1};
    ingest_stats st;
    char c3d[4096];
    snprintf(c3d, sizeof c3d, "%s/c3d", dir);
    char *paths[] = {c3d};
    rc = ingest_c3d(db, paths, 1, &o, &st, err);
    if (rc == PL_OK)
        fprintf(ctx->out, "2/7 imported %zu trials (%zu unchanged), %.1f MB\n", st.imported, st.unchanged,
                (double)st.bytes / 1e6);
    return rc;
}

static int compute_step(cmd_cli_ctx *ctx, sqlite3 *db, pl_err *err)
{
    compute_kin_options ko = {.msg = ctx->msg, .progress = 1};
    compute_kin_stats ks;
    int rc = compute_kin(db, &ko, &ks, err);
    if (rc != PL_OK && rc != PL_EPARTIAL)
        return rc;
    fprintf(ctx->out, "3/7 kinematics: %zu trials computed, %zu unchanged, %zu failed, %zu without a pitch cycle\n",
            ks.computed, ks.unchanged, ks.failed, ks.no_events);
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .msg = ctx->msg, .progress = 1};
    compute_dyn_stats ds;
    rc = compute_dyn_run(db, &dopt, &ds, err);
    if (rc != PL_OK && rc != PL_EPARTIAL)
        return rc;
    fprintf(ctx->out,
            "4/7 dynamics (lagrange and newton): %zu computed, %zu unchanged, %zu failed; "
            "largest Lagrange/Newton-Euler difference %.2g\n",
            ds.computed, ds.unchanged, ds.failed, ds.check_max_rel_diff);
    return PL_OK;
}

/* The report's fits, once. */
static int plan_step(cmd_cli_ctx *ctx, sqlite3 *db, pl_err *err)
{
    fit_plan_step *steps = calloc(FIT_PLAN_MAX_STEPS, sizeof *steps);
    if (!steps)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    size_t n = 0;
    int rc = fit_plan_builtin(steps, FIT_PLAN_MAX_STEPS, &n, err);
    if (!rc)
        rc = fit_plan_prepare(db, NULL, NULL, err);
    fit_plan_stats st = {0};
    if (!rc)
        rc = fit_plan_run(db, steps, n, NULL, ctx->msg, &st, err);
    free(steps);
    if (rc == PL_EPARTIAL)
        rc = PL_OK; /* each step that could not be fitted was reported; the report says so too */
    if (!rc)
        fprintf(ctx->out, "5/7 study plan: %zu fits stored, %zu not fitted\n", st.run, st.failed);
    return rc;
}

/* Forward simulations of the elbow and the EMG comparison of the first few pitches with
 * EMG, for Tables 7 and 8 (`pitchlab simulate`, `pitchlab emg` do the same per trial). */
#define DEMO_EXPLORE_TRIALS 3

static int explore_step(cmd_cli_ctx *ctx, sqlite3 *db, pl_err *err)
{
    sqlite3_stmt *st;
    /* A demo run again on its folder adds no second copy of these runs. */
    int rc = db_prepare(db,
                        "SELECT t.id, EXISTS (SELECT 1 FROM simulation s WHERE s.trial_id = t.id), "
                        "EXISTS (SELECT 1 FROM emg_result r WHERE r.trial_id = t.id) "
                        "FROM trial t JOIN trial_kinematics k ON k.trial_id = t.id AND k.status = 'ok' "
                        "AND k.events_status = 'ok' WHERE t.kind = 'pitch' AND t.n_analog > 0 ORDER BY t.id LIMIT 3",
                        &st, err);
    if (rc)
        return rc;
    long long ids[DEMO_EXPLORE_TRIALS];
    int done_sim[DEMO_EXPLORE_TRIALS], done_emg[DEMO_EXPLORE_TRIALS];
    size_t n = 0;
    while (n < DEMO_EXPLORE_TRIALS && sqlite3_step(st) == SQLITE_ROW) {
        done_sim[n] = sqlite3_column_int(st, 1);
        done_emg[n] = sqlite3_column_int(st, 2);
        ids[n++] = sqlite3_column_int64(st, 0);
    }
    sqlite3_finalize(st);
    size_t sims = 0, emgs = 0;
    for (size_t i = 0; i < n; i++) {
        pl_err e;
        pl_clear(&e);
        explore_simulate_opts so = {.trial_id = ids[i], .free_coords = "elbow_flexion", .rtol = NAN, .atol = NAN, .store = 1};
        explore_simulate_result *sr = NULL;
        if (done_sim[i] || explore_simulate(db, &so, &sr, &e) == PL_OK)
            sims++;
        else
            fprintf(ctx->msg, "pitchlab: demo: simulation of trial %lld: %s\n", ids[i], e.msg);
        explore_simulate_free(sr);
        pl_clear(&e);
        explore_emg_opts eo = {.trial_id = ids[i], .gain = NAN, .store = 1};
        explore_emg_result *er = NULL;
        if (done_emg[i] || explore_emg(db, &eo, &er, &e) == PL_OK)
            emgs++;
        else
            fprintf(ctx->msg, "pitchlab: demo: EMG of trial %lld: %s\n", ids[i], e.msg);
        explore_emg_free(er);
    }
    fprintf(ctx->out, "6/7 forward simulations (elbow flexion free): %zu trials; EMG vs model moments: %zu trials\n",
            sims, emgs);
    return PL_OK;
}

int cmd_demo(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *dir = NULL;
    if (cmd_cli_take_value(&argc, argv, "--dir", &dir, err) < 0)
        return PL_EUSAGE;
    int full = cmd_cli_take_flag(&argc, argv, "--full");
    int rc = cmd_cli_no_more_options(argc, argv, "demo", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "demo takes only --dir DIR, --full and --db (see: pitchlab help demo)");
    if (!dir)
        return pl_fail(err, PL_EUSAGE, "demo needs --dir DIR, the folder it works in (see: pitchlab help demo)");
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return pl_fail(err, PL_EIO, "%s: %s", dir, strerror(errno));
    double t0 = progress_now();
    if ((rc = synth_step(ctx, dir, full, err)))
        return rc;
    char path[4096];
    if (ctx->db_path && *ctx->db_path)
        snprintf(path, sizeof path, "%s", ctx->db_path);
    else
        snprintf(path, sizeof path, "%s/pitchlab.db", dir);
    sqlite3 *db;
    if ((rc = db_open(path, DB_OPEN_CREATE, &db, err)))
        return rc;
    rc = import_step(ctx, db, dir, err);
    if (!rc)
        rc = compute_step(ctx, db, err);
    if (!rc)
        rc = plan_step(ctx, db, err);
    if (!rc)
        rc = explore_step(ctx, db, err);
    if (!rc) {
        char out[4096];
        snprintf(out, sizeof out, "%s/report", dir);
        report_options ro = {.out_dir = out, .msg = ctx->msg, .progress = 1, .echo = ctx->out};
        report_stats rs;
        rc = report_write(db, &ro, &rs, err);
        if (!rc)
            fprintf(ctx->out, "\n7/7 report: %d tables, %d figures, %d fits%s (%.0f s in all; database %s)\n%s/report.html\n",
                    rs.tables, rs.figures, rs.fits, rs.pdf ? ", report.pdf" : ", no PDF (see above)",
                    progress_now() - t0, path, out);
    }
    db_close(db);
    return rc;
}
