/* cmd_curve.c - `pitchlab curve`: mixed models over the pitch cycle (the stage is
 * fit_curve.h).  Prints the t curve's summary (smoothness, thresholds, clusters and the
 * points where |t| passes the threshold) or, with --json, the object of
 * fit_curve_result_json. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd/cli.h"
#include "fit/fit_curve.h"
#include "base/db.h"

static void print_result(FILE *f, const fit_curve_result *r)
{
    const stats_curve_result *c = r->res;
    fprintf(f, "curve %lld%s%s%s: %s  contrast %s  (from %s)\n", r->id, r->label ? " \"" : "", r->label ? r->label : "",
            r->label ? "\"" : "", r->formula, r->contrast, r->view);
    fprintf(f, "%s fits at %zu points, %zu curves, %zu rows used, %zu dropped (NULL)\n",
            strchr(r->formula, '|') ? (r->reml ? "REML" : "ML") : "least-squares", c->npoints, r->n_curves, r->n_rows,
            r->n_dropped);
    fprintf(f, "smoothness FWHM %.4g points (%.4g %% of the cycle) from %zu residual curves\n", c->fwhm, c->fwhm_pct,
            c->ncurves_fwhm);
    fprintf(f, "RFT threshold (%s, alpha %g, df %.4g): %s%.5g\n", r->two_tailed ? "two-tailed" : "one-tailed", r->alpha,
            c->df_rft, r->two_tailed ? "|t| > " : "t > ", c->threshold_rft);
    if (c->nperm)
        fprintf(f, "permutation threshold (%zu permutations %s%s): %s%.5g\n", c->nperm, r->block ? "within " : "of all curves",
                r->block ? r->block : "", r->two_tailed ? "|t| > " : "t > ", c->threshold_perm);
    fprintf(f, "\nclusters (RFT):%s\n", c->nclusters ? "" : " none");
    if (c->nclusters)
        fprintf(f, " %10s %10s %12s %5s %10s\n", "start %", "end %", "extent %", "sign", "p");
    for (size_t k = 0; k < c->nclusters; k++) {
        const stats_curve_cluster *cl = &c->clusters[k];
        fprintf(f, " %10.2f %10.2f %12.2f %5s %10.3g\n", cl->start_pct, cl->end_pct, cl->extent_pct,
                cl->sign > 0 ? "+" : "-", cl->p);
    }
    if (c->nperm) {
        fprintf(f, "\nclusters (permutation, cluster-extent p):%s\n", c->nclusters_perm ? "" : " none");
        if (c->nclusters_perm)
            fprintf(f, " %10s %10s %12s %5s %10s\n", "start %", "end %", "extent %", "sign", "p");
        for (size_t k = 0; k < c->nclusters_perm; k++) {
            const stats_curve_cluster *cl = &c->clusters_perm[k];
            fprintf(f, " %10.2f %10.2f %12.2f %5s %10.3g\n", cl->start_pct, cl->end_pct, cl->extent_pct,
                    cl->sign > 0 ? "+" : "-", cl->p);
        }
    }
    fprintf(f, "\n %6s %12s %10s %8s %9s %10s\n", "pct", "estimate", "SE", "df", "t", "p");
    for (size_t q = 0; q < c->npoints; q++) {
        const stats_curve_point *p = &c->points[q];
        fprintf(f, " %6.1f %12.5g %10.4g %8.4g %9.4f %10.3g%s\n", p->pct, p->estimate, p->se, p->df, p->t, p->p,
                fabs(p->t) > c->threshold_rft && (r->two_tailed || p->t > 0) ? "  > RFT" : "");
    }
}

int cmd_curve(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    fit_curve_options o;
    fit_curve_options_default(&o);
    const char *view = NULL, *outcome = NULL, *rhs = NULL, *contrast = NULL, *perm = NULL, *seed = NULL,
               *alpha = NULL, *jobs = NULL;
    int rc = PL_OK;
    if (cmd_cli_take_value(&argc, argv, "--view", &view, err) < 0 || cmd_cli_take_value(&argc, argv, "--outcome", &outcome, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--formula", &rhs, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--contrast", &contrast, err) < 0 || cmd_cli_take_value(&argc, argv, "--perm", &perm, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--seed", &seed, err) < 0 || cmd_cli_take_value(&argc, argv, "--alpha", &alpha, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--factor", &o.factor, err) < 0 || cmd_cli_take_value(&argc, argv, "--name", &o.label, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--jobs", &jobs, err) < 0)
        rc = PL_EUSAGE;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    o.two_tailed = !cmd_cli_take_flag(&argc, argv, "--one-tailed");
    o.reml = !cmd_cli_take_flag(&argc, argv, "--ml");
    if (!rc)
        rc = cmd_cli_no_more_options(argc, argv, "curve", err);
    if (!rc && argc > 1)
        rc = pl_fail(err, PL_EUSAGE, "curve takes no argument \"%s\" (see: pitchlab help curve)", argv[1]);
    if (!rc && (!view || !outcome || !rhs || !contrast))
        rc = pl_fail(err, PL_EUSAGE, "curve needs --view, --outcome, --formula and --contrast (see: pitchlab help curve)");
    size_t n;
    if (!rc && perm)
        rc = cmd_cli_parse_size("--perm", perm, &o.nperm, err);
    if (!rc && seed && !(rc = cmd_cli_parse_size("--seed", seed, &n, err)))
        o.seed = (uint64_t)n;
    if (!rc && alpha)
        rc = cmd_cli_parse_double("--alpha", alpha, &o.alpha, err);
    if (!rc && jobs)
        rc = cmd_cli_parse_jobs("--jobs", jobs, &o.jobs, err);
    sqlite3 *db = NULL;
    if (!rc)
        rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    fit_curve_result *r = NULL;
    if (!rc)
        rc = fit_curve_run(db, view, outcome, rhs, contrast, &o, &r, err);
    if (!rc && json) {
        sbuf b;
        sbuf_init(&b);
        fit_curve_result_json(r, &b);
        rc = cmd_cli_put_json(ctx->out, &b, err);
    } else if (!rc) {
        print_result(ctx->out, r);
    }
    for (size_t q = 0; !rc && q < r->res->npoints; q++)
        if (!r->res->points[q].converged) {
            fprintf(ctx->msg, "pitchlab: warning: curve %lld: the fit at %g %% stopped before converging\n", r->id,
                    r->res->points[q].pct);
            break;
        }
    fit_curve_result_free(r);
    db_close(db);
    return rc;
}
