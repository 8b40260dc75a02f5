/* cmd_compute.c - `pitchlab compute [--trial ID] [--force] [--jobs N] [--model M]`: the
 * kinematics stage (compute_kin.h), then the dynamics stage (compute_dyn.h) for the chosen
 * models, over every imported trial or one.  Each stage skips what has not changed. */
#include <stdlib.h>
#include <string.h>

#include "cmd/cli.h"
#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/db.h"

typedef struct compute_options {
    long long trial_id; /* 0: every trial */
    int force;
    int jobs;
    int models; /* COMPUTE_DYN_* bits; 0: kinematics only (--model none) */
    shard_spec shard;
} compute_options;

static int parse_options(int argc, char **argv, compute_options *co, pl_err *err)
{
    const char *trial = NULL, *jobs = NULL, *model = NULL, *shard = NULL;
    memset(co, 0, sizeof *co);
    co->force = cmd_cli_take_flag(&argc, argv, "--force");
    if (cmd_cli_take_value(&argc, argv, "--trial", &trial, err) < 0 || cmd_cli_take_value(&argc, argv, "--jobs", &jobs, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--model", &model, err) < 0 || cmd_cli_take_value(&argc, argv, "--shard", &shard, err) < 0)
        return PL_EUSAGE;
    if (shard && cmd_cli_parse_shard("--shard", shard, &co->shard, err))
        return PL_EUSAGE;
    if (!model || !strcmp(model, "lagrange"))
        co->models = COMPUTE_DYN_LAGRANGE;
    else if (!strcmp(model, "newton"))
        co->models = COMPUTE_DYN_NEWTON;
    else if (!strcmp(model, "both"))
        co->models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON;
    else if (!strcmp(model, "none"))
        co->models = 0;
    else
        return pl_fail(err, PL_EUSAGE, "--model takes lagrange, newton, both or none, not \"%s\"", model);
    int rc = cmd_cli_no_more_options(argc, argv, "compute", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "compute takes no arguments, not \"%s\" (see: pitchlab help compute)", argv[1]);
    if (trial && (rc = cmd_cli_parse_id("--trial", trial, &co->trial_id, err)))
        return rc;
    if (jobs && (rc = cmd_cli_parse_jobs("--jobs", jobs, &co->jobs, err)))
        return rc;
    return PL_OK;
}

static int run_kinematics(cmd_cli_ctx *ctx, sqlite3 *db, const compute_options *co, pl_err *err)
{
    compute_kin_options o = {.trial_id = co->trial_id, .force = co->force, .jobs = co->jobs, .msg = ctx->msg,
                             .progress = 1, .shard = co->shard};
    compute_kin_stats st;
    int rc = compute_kin(db, &o, &st, err);
    if (rc == PL_OK || rc == PL_EPARTIAL)
        fprintf(ctx->out, "kinematics: %zu trials: %zu computed (%zu without a pitch cycle), %zu unchanged, %zu failed\n",
                st.trials, st.computed, st.no_events, st.unchanged, st.failed);
    return rc;
}

static int run_dynamics(cmd_cli_ctx *ctx, sqlite3 *db, const compute_options *co, pl_err *err)
{
    compute_dyn_options o = {.models = co->models, .trial_id = co->trial_id, .force = co->force, .jobs = co->jobs,
                             .msg = ctx->msg, .shard = co->shard,
                             .progress = 1};
    compute_dyn_stats st;
    int rc = compute_dyn_run(db, &o, &st, err);
    if (rc == PL_OK || rc == PL_EPARTIAL)
        fprintf(ctx->out,
                "dynamics: %zu trial-model pairs: %zu computed (%zu without a pitch cycle), %zu unchanged, %zu failed; "
                "largest Lagrange/Newton-Euler difference %.2g%s\n",
                st.trials, st.computed, st.no_cycle, st.unchanged, st.failed, st.check_max_rel_diff,
                st.check_flagged ? " (over tolerance: see trial_dynamics.check_max_rel_diff)" : "");
    return rc;
}

int cmd_compute(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    compute_options co;
    int rc = parse_options(argc, argv, &co, err);
    if (rc)
        return rc;
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err)))
        return rc;
    rc = run_kinematics(ctx, db, &co, err);
    /* Moments for the trials whose kinematics computed; a partial kinematics run still
     * lets the rest of the cohort through, and the worse status is returned. */
    if ((rc == PL_OK || rc == PL_EPARTIAL) && co.models) {
        pl_err derr;
        pl_clear(&derr);
        int drc = run_dynamics(ctx, db, &co, &derr);
        if (drc != PL_OK && (rc == PL_OK || drc != PL_EPARTIAL)) {
            rc = drc;
            *err = derr;
        }
    }
    db_close(db);
    return rc;
}
