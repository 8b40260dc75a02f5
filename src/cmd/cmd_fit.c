/* cmd_fit.c - `pitchlab fit` and `pitchlab compare` (MODEL.md 9; the stage is fit.h).
 *
 * Parses the options, runs the stage, and prints the stored result: a readable table in the
 * layout of R's summary() / anova() / emmeans by default, or with --json the object of
 * fit_result_json (the key names of ../shared/data/stats reference records). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd/cli.h"
#include "base/db.h"
#include "fit/fit.h"

/* Level orders given on the command line: --relevel F=L (one level first) and
 * --levels F=A,B,C (these first, in this order).  Each option may repeat. */
#define CMD_FIT_MAX_ORDERS 16
#define CMD_FIT_MAX_LEVELS 256
/* --at x=V may repeat this often. */
#define CMD_FIT_MAX_AT 16

typedef struct order_args {
    size_t n;
    fit_level_order orders[CMD_FIT_MAX_ORDERS];
    char *text[CMD_FIT_MAX_ORDERS];
    const char *levels[CMD_FIT_MAX_ORDERS][CMD_FIT_MAX_LEVELS];
} order_args;

static void orders_free(order_args *oa)
{
    for (size_t i = 0; i < oa->n; i++)
        free(oa->text[i]);
}

static int take_orders(int *argc, char **argv, const char *opt, int many, order_args *oa, pl_err *err)
{
    const char *v;
    int got;
    while ((got = cmd_cli_take_value(argc, argv, opt, &v, err)) == 1) {
        if (oa->n == CMD_FIT_MAX_ORDERS)
            return pl_fail(err, PL_EUSAGE, "at most %d level orders", CMD_FIT_MAX_ORDERS);
        const char *eq = strchr(v, '=');
        if (!eq || eq == v || !eq[1])
            return pl_fail(err, PL_EUSAGE, "%s takes FACTOR=LEVEL%s, not \"%s\"", opt, many ? ",LEVEL..." : "", v);
        char *t = malloc(strlen(v) + 1);
        if (!t)
            return pl_fail(err, PL_ENOMEM, "out of memory");
        strcpy(t, v);
        size_t i = oa->n++;
        oa->text[i] = t;
        t[eq - v] = '\0';
        size_t k = 0;
        char *lv = t + (eq - v) + 1;
        if (many) {
            for (char *tok = strtok(lv, ","); tok; tok = strtok(NULL, ",")) {
                if (k == CMD_FIT_MAX_LEVELS)
                    return pl_fail(err, PL_EUSAGE, "%s: at most %d levels", opt, CMD_FIT_MAX_LEVELS);
                oa->levels[i][k++] = tok;
            }
        } else {
            oa->levels[i][k++] = lv;
        }
        oa->orders[i] = (fit_level_order){.column = t, .levels = oa->levels[i], .nlevels = k};
    }
    return got < 0 ? PL_EUSAGE : PL_OK;
}

/* The options both commands share. */
static int take_common(int *argc, char **argv, fit_options *o, order_args *oa, const char **view, int *json,
                       pl_err *err)
{
    const char *ddf = NULL, *adjust = NULL;
    fit_options_default(o);
    if (cmd_cli_take_value(argc, argv, "--adjust", &adjust, err) < 0)
        return PL_EUSAGE;
    if (adjust && stats_contrast_adjust_parse(adjust, &o->adjust))
        return pl_fail(err, PL_EUSAGE, "--adjust takes tukey, bonferroni, holm, sidak or none, not \"%s\"", adjust);
    if (cmd_cli_take_value(argc, argv, "--view", view, err) < 0 || cmd_cli_take_value(argc, argv, "--ddf", &ddf, err) < 0 ||
        cmd_cli_take_value(argc, argv, "--name", &o->label, err) < 0)
        return PL_EUSAGE;
    int rc = take_orders(argc, argv, "--relevel", 0, oa, err);
    if (!rc)
        rc = take_orders(argc, argv, "--levels", 1, oa, err);
    if (rc)
        return rc;
    o->reml = !cmd_cli_take_flag(argc, argv, "--ml");
    *json = cmd_cli_take_flag(argc, argv, "--json");
    if (ddf && fit_ddf_parse(ddf, &o->ddf))
        return pl_fail(err, PL_EUSAGE, "--ddf takes satterthwaite, kenward-roger or containment, not \"%s\"", ddf);
    o->orders = oa->orders;
    o->norders = oa->n;
    return PL_OK;
}

/* A number in a table cell: %.*g, "NA" (R's word) where there is none. */
static void cell(FILE *f, int width, double v, int digits)
{
    if (isfinite(v))
        fprintf(f, " %*.*g", width, digits, v);
    else
        fprintf(f, " %*s", width, "NA");
}

/* p values as R prints them: tiny ones as "<2e-16". */
static void pcell(FILE *f, double p)
{
    if (!isfinite(p))
        fprintf(f, " %10s", "NA");
    else if (p < 2e-16)
        fprintf(f, " %10s", "<2e-16");
    else
        fprintf(f, " %10.3g", p);
}

static int name_width(size_t n, const char *(*get)(const void *, size_t), const void *ctx, int floor)
{
    int w = floor;
    for (size_t i = 0; i < n; i++) {
        int l = (int)strlen(get(ctx, i));
        if (l > w)
            w = l;
    }
    return w;
}

static const char *coef_name(const void *ctx, size_t i) { return ((const fit_coef *)ctx)[i].term; }
static const char *anova_name(const void *ctx, size_t i) { return ((const fit_ftest *)ctx)[i].term; }
static const char *emm_name(const void *ctx, size_t i) { return ((const fit_emmean *)ctx)[i].level; }
static const char *con_name(const void *ctx, size_t i) { return ((const fit_contrast *)ctx)[i].contrast; }

static const char *method_title(fit_ddf_method m)
{
    return m == FIT_DDF_KENWARD_ROGER ? "Kenward-Roger" : m == FIT_DDF_CONTAINMENT ? "containment" : "Satterthwaite";
}

static void print_result(FILE *f, const fit_result *r)
{
    fprintf(f, "%s %lld%s%s%s: %s  (from %s)\n", r->kind, r->id, r->label ? " \"" : "", r->label ? r->label : "",
            r->label ? "\"" : "", r->formula, r->view);
    int is_lm = r->model && !strcmp(r->model, "lm");
    fprintf(f, "%s, %zu rows used, %zu dropped (NULL)%s%s%s", is_lm ? "linear model (least squares, no random-effects term)"
            : r->reml ? "REML fit" : "ML fit", r->n_used, r->n_dropped, r->weights ? ", weights " : "",
            r->weights ? r->weights : "", r->ngroups ? "; groups:" : "");
    for (size_t g = 0; g < r->ngroups; g++)
        fprintf(f, " %s %zu", r->groups[g].factor, r->groups[g].nlevels);
    fprintf(f, "\n%s %.10g  logLik %.10g  AIC %.10g  BIC %.10g  (df %zu)\n",
            r->reml ? "REML criterion" : "-2 logLik", r->criterion, r->loglik, r->aic, r->bic, r->loglik_df);
    fprintf(f, "%s after %zu iterations (%s)%s\n", r->converged ? "converged" : "NOT CONVERGED", r->iterations,
            r->optimizer_message, r->singular ? "; boundary (singular) fit" : "");

    fprintf(f, "\nRandom effects:\n %-12s %-14s %14s %14s %8s\n", "Groups", "Name", "Variance", "Std.Dev.", "Corr");
    for (size_t i = 0; i < r->nvarcomp; i++) {
        const fit_varcomp *v = &r->varcomp[i];
        if (v->var2)
            fprintf(f, " %-12s %-14s %14s %14s %8.3f  (with %s)\n", v->grp, v->var1, "", "", v->sdcor, v->var2);
        else
            fprintf(f, " %-12s %-14s %14.6g %14.6g\n", v->grp, v->var1 ? v->var1 : "", v->vcov, v->sdcor);
    }
    if (is_lm)
        fprintf(f, "\nR^2 %.4f", r->r2_marginal);
    else
        fprintf(f, "\nR^2 marginal %.4f, conditional %.4f (Nakagawa & Schielzeth); ICC:", r->r2_marginal,
                r->r2_conditional);
    for (size_t g = 0; g < r->nicc; g++)
        fprintf(f, " %s %.4f", r->icc[g].group, r->icc[g].icc);
    fputc('\n', f);
    for (size_t k = 0; k < r->ninference; k++) {
        const fit_inference *in = &r->inference[k];
        const char *mt = is_lm ? "residual" : method_title(in->method);
        int w = name_width(r->p, coef_name, in->coef, 4);
        fprintf(f, "\nFixed effects (%s df):\n %-*s %14s %12s %10s %10s %10s\n", mt, w, "term",
                "Estimate", "Std. Error", "df", "t value", "Pr(>|t|)");
        for (size_t j = 0; j < r->p; j++) {
            const fit_coef *c = &in->coef[j];
            fprintf(f, " %-*s", w, c->term);
            cell(f, 14, c->estimate, 7);
            cell(f, 12, c->std_error, 6);
            cell(f, 10, c->df, 5);
            cell(f, 10, c->t_value, 4);
            pcell(f, c->p_value);
            fputc('\n', f);
        }
        fprintf(f, " Pr(>|t|): two-sided p value of the t test that the coefficient is 0, on the df shown\n");
        if (r->nanova) {
            w = name_width(r->nanova, anova_name, in->anova, 4);
            fprintf(f, "\nType III tests (%s df):\n %-*s %12s %12s %6s %10s %10s %10s\n", mt, w,
                    "term", "Sum Sq", "Mean Sq", "NumDF", "DenDF", "F value", "Pr(>F)");
            for (size_t t = 0; t < r->nanova; t++) {
                const fit_ftest *a = &in->anova[t];
                fprintf(f, " %-*s", w, a->term);
                cell(f, 12, a->sum_sq, 6);
                cell(f, 12, a->mean_sq, 6);
                cell(f, 6, a->num_df, 3);
                cell(f, 10, a->den_df, 5);
                cell(f, 10, a->f_value, 4);
                pcell(f, a->p_value);
                fputc('\n', f);
            }
        }
        for (size_t q = 0; q < r->npairwise; q++) {
            const fit_pairwise *pw = &in->pairwise[q];
            w = name_width(pw->nlevels, emm_name, pw->emmeans, 5);
            fprintf(f, "\nemmeans of %s (%s df, 95%% CI):\n %-*s %12s %10s %10s %12s %12s\n", pw->factor,
                    mt, w, "level", "emmean", "SE", "df", "lower.CL", "upper.CL");
            for (size_t i = 0; i < pw->nlevels; i++) {
                const fit_emmean *e = &pw->emmeans[i];
                fprintf(f, " %-*s", w, e->level);
                cell(f, 12, e->emmean, 6);
                cell(f, 10, e->std_error, 4);
                cell(f, 10, e->df, 5);
                cell(f, 12, e->lower_cl, 6);
                cell(f, 12, e->upper_cl, 6);
                fputc('\n', f);
            }
            w = name_width(pw->ncontrasts, con_name, pw->contrasts, 8);
            int extra = pw->adjust != STATS_CONTRAST_ADJUST_TUKEY && pw->adjust != STATS_CONTRAST_ADJUST_NONE;
            char adjname[32];
            snprintf(adjname, sizeof adjname, "p.%s", stats_contrast_adjust_name(pw->adjust));
            fprintf(f, "\npairwise contrasts of %s (p: unadjusted; p.tukey: Tukey for %zu means%s%s%s):\n"
                       " %-*s %12s %10s %10s %10s %10s %10s%s%*s\n",
                    pw->factor, pw->nlevels, extra ? "; " : "", extra ? adjname : "",
                    extra ? (pw->adjust == STATS_CONTRAST_ADJUST_SIDAK ? ": Sidak" : pw->adjust == STATS_CONTRAST_ADJUST_HOLM ? ": Holm" : ": Bonferroni") : "",
                    w, "contrast", "estimate", "SE", "df", "t.ratio", "p", "p.tukey", extra ? " " : "", extra ? 10 : 0,
                    extra ? adjname : "");
            for (size_t c = 0; c < pw->ncontrasts; c++) {
                const fit_contrast *ct = &pw->contrasts[c];
                fprintf(f, " %-*s", w, ct->contrast);
                cell(f, 12, ct->estimate, 6);
                cell(f, 10, ct->std_error, 4);
                cell(f, 10, ct->df, 5);
                cell(f, 10, ct->t_value, 4);
                pcell(f, ct->p_value);
                pcell(f, ct->p_tukey);
                if (extra)
                    pcell(f, ct->p_adjusted);
                fputc('\n', f);
            }
        }
    }
}

/* The intervals and the equal-slopes test, after the tables of print_result. */
static void print_extras(FILE *f, const fit_result *r)
{
    if (r->trend_var) {
        fprintf(f, "\ntrends of %s (emtrends: change per unit of %s; Satterthwaite df, 95%% CI):\n"
                   " %-12s %-12s %12s %10s %10s %12s %12s %10s\n",
                r->formula, r->trend_var, "factor", "level", "trend", "SE", "df", "lower.CL", "upper.CL", "p");
        for (size_t i = 0; i < r->ntrends; i++) {
            const fit_trend *t = &r->trends[i];
            fprintf(f, " %-12s %-12s", t->factor ? t->factor : "", t->level);
            cell(f, 12, t->trend, 6);
            cell(f, 10, t->se, 4);
            cell(f, 10, t->df, 5);
            cell(f, 12, t->lower, 6);
            cell(f, 12, t->upper, 6);
            pcell(f, t->p);
            fputc('\n', f);
        }
    }
    if (r->nconfint) {
        fprintf(f, "\n%.0f%% confidence intervals (%s):\n %-24s %14s %14s\n", 100 * r->confint[0].level,
                r->confint[0].method, "term", "lower", "upper");
        for (size_t i = 0; i < r->nconfint; i++) {
            fprintf(f, " %-24s", r->confint[i].term);
            cell(f, 14, r->confint[i].lower, 7);
            cell(f, 14, r->confint[i].upper, 7);
            fputc('\n', f);
        }
    }
    if (r->has_equal_slopes) {
        const fit_coef *e = &r->equal_slopes;
        fprintf(f, "\nwithin and between slopes (Satterthwaite df, %.0f%% CI):\n %-28s %12s %10s %10s %10s %12s %12s\n",
                100 * r->conf_level, "term", "estimate", "SE", "df", "p", "lower", "upper");
        for (int k = 0; k < 2; k++) {
            const fit_coef *c = &r->inference[0].coef[r->slope_coef[k]];
            fprintf(f, " %-28s", c->term);
            cell(f, 12, c->estimate, 6);
            cell(f, 10, c->std_error, 4);
            cell(f, 10, c->df, 5);
            pcell(f, c->p_value);
            cell(f, 12, r->slope_lower[k], 6);
            cell(f, 12, r->slope_upper[k], 6);
            fputc('\n', f);
        }
        fprintf(f, " equal slopes (%s): estimate", e->term);
        cell(f, 10, e->estimate, 6);
        fprintf(f, " SE");
        cell(f, 8, e->std_error, 4);
        fprintf(f, " df");
        cell(f, 8, e->df, 5);
        fprintf(f, " t");
        cell(f, 8, e->t_value, 4);
        fprintf(f, " p");
        pcell(f, e->p_value);
        fputc('\n', f);
    }
}

static int finish(cmd_cli_ctx *ctx, const fit_result *r, int json, pl_err *err)
{
    if (json) {
        sbuf b;
        sbuf_init(&b);
        fit_result_json(r, &b);
        int rc = cmd_cli_put_json(ctx->out, &b, err);
        if (rc)
            return rc;
    } else {
        print_result(ctx->out, r);
        print_extras(ctx->out, r);
    }
    if (!r->converged)
        fprintf(ctx->msg, "pitchlab: warning: fit %lld: the optimizer stopped before converging (%s)\n", r->id,
                r->optimizer_message);
    return PL_OK;
}

/* fit --compare NAME1 NAME2 [--json]: the likelihood-ratio test of two stored fits. */
static int run_lrt(cmd_cli_ctx *ctx, const char *name1, const char *name2, int json, pl_err *err)
{
    sqlite3 *db = NULL;
    fit_lrt *t = NULL;
    int rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    if (!rc)
        rc = fit_lrt_run(db, name1, name2, &t, err);
    if (!rc && json) {
        sbuf b;
        sbuf_init(&b);
        fit_lrt_json(t, &b);
        rc = cmd_cli_put_json(ctx->out, &b, err);
    } else if (!rc) {
        fprintf(ctx->out, "Likelihood-ratio test (both models refitted by ML, as lme4's anova):\n"
                          " %-16s %6s %12s %12s %12s %12s\n", "model", "npar", "AIC", "BIC", "logLik", "deviance");
        for (int k = 0; k < 2; k++) {
            const fit_lrt_model *m = &t->models[k];
            fprintf(ctx->out, " %-16s %6zu", m->name, m->npar);
            cell(ctx->out, 12, m->aic, 8);
            cell(ctx->out, 12, m->bic, 8);
            cell(ctx->out, 12, m->loglik, 8);
            cell(ctx->out, 12, m->deviance, 8);
            fputc('\n', ctx->out);
        }
        fprintf(ctx->out, " Chisq %.6g on %g df, p", t->chisq, t->df);
        pcell(ctx->out, t->p);
        fprintf(ctx->out, "\n p: P[chi^2 > Chisq], the test that the larger model fits no better\n");
        for (int k = 0; k < 2; k++)
            fprintf(ctx->out, " %s: fit %lld, %s  (from %s)\n", t->models[k].name, t->models[k].fit_id,
                    t->models[k].formula, t->models[k].view);
    }
    fit_lrt_free(t);
    db_close(db);
    return rc;
}

int cmd_fit(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--plan"))
            return cmd_fit_plan(ctx, argc, argv, err); /* the study plan: fit_plan.h */
    const char *compare1 = NULL;
    if (cmd_cli_take_value(&argc, argv, "--compare", &compare1, err) < 0)
        return PL_EUSAGE;
    if (compare1) {
        int json = cmd_cli_take_flag(&argc, argv, "--json");
        int rc = cmd_cli_no_more_options(argc, argv, "fit", err);
        if (!rc && argc != 2)
            rc = pl_fail(err, PL_EUSAGE, "fit --compare takes two fit names: --compare NAME1 NAME2");
        return rc ? rc : run_lrt(ctx, compare1, argv[1], json, err);
    }
    fit_options o;
    order_args oa = {0};
    const char *view = NULL, *formula_text = NULL;
    int json = 0;
    const char *outcome = NULL, *confint = NULL, *level = NULL, *atv;
    char built[512];
    stats_design_at at[CMD_FIT_MAX_AT];
    int got;
    int rc = take_common(&argc, argv, &o, &oa, &view, &json, err);
    if (!rc && (cmd_cli_take_value(&argc, argv, "--formula", &formula_text, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--decompose", &o.decompose, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--group", &o.decompose_group, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--outcome", &outcome, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--confint", &confint, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--level", &level, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--weights", &o.weights, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--trend", &o.trend, err) < 0))
        rc = PL_EUSAGE;
    while (!rc && (got = cmd_cli_take_value(&argc, argv, "--at", &atv, err)) != 0) {
        const char *eq = got > 0 ? strchr(atv, '=') : NULL;
        char *end = NULL;
        if (got < 0)
            rc = PL_EUSAGE;
        else if (o.nat == CMD_FIT_MAX_AT)
            rc = pl_fail(err, PL_EUSAGE, "at most %d --at values", CMD_FIT_MAX_AT);
        else if (!eq || eq == atv || !eq[1] || (strtod(eq + 1, &end), *end))
            rc = pl_fail(err, PL_EUSAGE, "--at takes NAME=NUMBER, not \"%s\"", atv);
        else {
            /* the name is the text before '=' in argv itself, cut there */
            *(char *)eq = '\0';
            at[o.nat++] = (stats_design_at){atv, strtod(eq + 1, NULL)};
            o.at = at;
        }
    }
    if (!rc)
        o.store_obs = cmd_cli_take_flag(&argc, argv, "--residuals");
    if (!rc)
        rc = cmd_cli_no_more_options(argc, argv, "fit", err);
    if (!rc)
        cmd_cli_end_options(&argc, argv);
    if (!rc && argc > 1)
        rc = pl_fail(err, PL_EUSAGE, "fit takes no argument \"%s\" (see: pitchlab help fit)", argv[1]);
    if (!rc && confint) {
        if (!strcmp(confint, "wald"))
            o.confint = FIT_CI_WALD;
        else if (!strcmp(confint, "profile"))
            o.confint = FIT_CI_PROFILE;
        else
            rc = pl_fail(err, PL_EUSAGE, "--confint takes wald or profile, not \"%s\"", confint);
    }
    if (!rc && level) {
        char *end;
        o.conf_level = strtod(level, &end);
        if (*end || !(o.conf_level > 0 && o.conf_level < 1))
            rc = pl_fail(err, PL_EUSAGE, "--level takes a number between 0 and 1, not \"%s\"", level);
    }
    if (!rc && (!o.decompose) != (!o.decompose_group))
        rc = pl_fail(err, PL_EUSAGE, "--decompose X and --group G go together (see: pitchlab help fit)");
    if (!rc && outcome && (formula_text || !o.decompose))
        rc = pl_fail(err, PL_EUSAGE, "--outcome is for --decompose without --formula (see: pitchlab help fit)");
    if (!rc && outcome) {
        /* The decomposition alone: outcome ~ within + between + (1 | group). */
        if ((size_t)snprintf(built, sizeof built, "%s ~ (1 | %s)", outcome, o.decompose_group) >= sizeof built)
            rc = pl_fail(err, PL_EUSAGE, "--outcome and --group names too long");
        formula_text = built;
    }
    if (!rc && (!view || !formula_text))
        rc = pl_fail(err, PL_EUSAGE, "fit needs --view NAME and --formula '...' (see: pitchlab help fit)");
    sqlite3 *db = NULL;
    if (!rc)
        rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    fit_result *r = NULL;
    if (!rc)
        rc = fit_run(db, view, formula_text, &o, &r, err);
    if (!rc)
        rc = finish(ctx, r, json, err);
    fit_result_free(r);
    db_close(db);
    orders_free(&oa);
    return rc;
}

int cmd_compare(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    fit_options o;
    order_args oa = {0};
    const char *view = NULL, *outcome = NULL, *by = NULL, *group = NULL;
    int json = 0;
    int rc = take_common(&argc, argv, &o, &oa, &view, &json, err);
    if (!rc && (cmd_cli_take_value(&argc, argv, "--outcome", &outcome, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--by", &by, err) < 0 ||
                cmd_cli_take_value(&argc, argv, "--group", &group, err) < 0))
        rc = PL_EUSAGE;
    if (!rc)
        rc = cmd_cli_no_more_options(argc, argv, "compare", err);
    if (!rc)
        cmd_cli_end_options(&argc, argv);
    if (!rc && argc > 1)
        rc = pl_fail(err, PL_EUSAGE, "compare takes no argument \"%s\" (see: pitchlab help compare)", argv[1]);
    if (!rc && (!view || !outcome || !by || !group))
        rc = pl_fail(err, PL_EUSAGE, "compare needs --view, --outcome, --by and --group (see: pitchlab help compare)");
    sqlite3 *db = NULL;
    if (!rc)
        rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    fit_result *r = NULL;
    if (!rc)
        rc = fit_compare(db, view, outcome, by, group, &o, &r, err);
    if (!rc && !json) {
        fprintf(ctx->out, "%s by %s (%s per %s):\n %-12s %10s %10s %14s %12s\n", outcome, by, "rows", group, "level",
                "n groups", "n rows", "mean", "SD");
        for (size_t i = 0; i < r->nlevel_stats; i++) {
            const fit_level_stat *ls = &r->level_stats[i];
            fprintf(ctx->out, " %-12s %10zu %10zu", ls->level, ls->n_groups, ls->n_obs);
            cell(ctx->out, 14, ls->mean, 6);
            cell(ctx->out, 12, ls->sd, 5);
            fputc('\n', ctx->out);
        }
        fputc('\n', ctx->out);
    }
    if (!rc)
        rc = finish(ctx, r, json, err);
    fit_result_free(r);
    db_close(db);
    orders_free(&oa);
    return rc;
}
