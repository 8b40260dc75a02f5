/* cmd_explore.c - the explorer commands (MODEL.md 8 and 10): `pitchlab simulate`,
 * `pitchlab calibrate`, `pitchlab emg` and `pitchlab whatif`.  Each parses its options,
 * calls its stage in explore.h and prints a table (or JSON); the usage texts are in main.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd/cli.h"
#include "base/sbuf.h"
#include "base/db.h"
#include "explore/explore.h"

#define LB_KG 0.45359237

/* ---- option parsing ------------------------------------------------------------------------- */

static int take(int *argc, char **argv, const char *name, const char **v, pl_err *err)
{
    *v = NULL;
    return cmd_cli_take_value(argc, argv, name, v, err) < 0 ? PL_EUSAGE : PL_OK;
}

/* Every occurrence of a repeatable option, in order. */
static int take_all(int *argc, char **argv, const char *name, const char **v, size_t cap, size_t *n, pl_err *err)
{
    *n = 0;
    for (;;) {
        const char *x = NULL;
        int r = cmd_cli_take_value(argc, argv, name, &x, err);
        if (r < 0)
            return PL_EUSAGE;
        if (r == 0)
            return PL_OK;
        if (*n == cap)
            return pl_fail(err, PL_EUSAGE, "%s given more than %zu times", name, cap);
        v[(*n)++] = x;
    }
}

/* The checks every explorer command ends its parsing with. */
static int finish(int argc, char **argv, const char *cmd, const char *trial, pl_err *err)
{
    int rc = cmd_cli_no_more_options(argc, argv, cmd, err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "%s takes no arguments, not \"%s\" (see: pitchlab help %s)", cmd, argv[1], cmd);
    if (!trial)
        return pl_fail(err, PL_EUSAGE, "%s needs --trial ID (see: pitchlab help %s)", cmd, cmd);
    return PL_OK;
}

static void json_string(FILE *out, const char *s)
{
    sbuf b;
    sbuf_init(&b);
    sbuf_add_json_string(&b, s);
    fputs(sbuf_str(&b), out);
    sbuf_free(&b);
}

static void json_number(FILE *out, double v)
{
    if (isfinite(v))
        fprintf(out, "%.10g", v);
    else
        fputs("null", out);
}

static void json_array(FILE *out, const double *v, size_t n)
{
    fputc('[', out);
    for (size_t i = 0; i < n; i++) {
        if (i)
            fputc(',', out);
        json_number(out, v[i]);
    }
    fputc(']', out);
}

static void text_number(FILE *out, const char *fmt, double v)
{
    if (isfinite(v))
        fprintf(out, fmt, v);
    else
        fprintf(out, "%12s", "-");
}

/* ---- whatif --------------------------------------------------------------------------------- */

int cmd_whatif(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial, *save, *set_name, *changes[EXPLORE_MAX_CHANGES];
    size_t nchange = 0;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    int rc = take(&argc, argv, "--trial", &trial, err);
    if (!rc)
        rc = take(&argc, argv, "--save", &save, err);
    if (!rc)
        rc = take(&argc, argv, "--muscle-set", &set_name, err);
    if (!rc)
        rc = take_all(&argc, argv, "--set", changes, EXPLORE_MAX_CHANGES, &nchange, err);
    if (!rc)
        rc = finish(argc, argv, "whatif", trial, err);
    if (!rc && nchange == 0)
        rc = pl_fail(err, PL_EUSAGE, "whatif needs at least one --set CHANGE, e.g. --set 'trunk_lean+=10deg'");
    explore_whatif_opts o = {.changes = changes, .nchange = nchange, .muscle_set = set_name, .save_name = save};
    if (!rc)
        rc = cmd_cli_parse_id("--trial", trial, &o.trial_id, err);
    if (rc)
        return rc;
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err)))
        return rc;
    explore_whatif_result *r = NULL;
    rc = explore_whatif(db, &o, &r, err);
    db_close(db);
    if (rc)
        return rc;
    FILE *out = ctx->out;
    if (json) {
        fprintf(out, "{\"trial\": %lld, \"changes\": [", r->trial_id);
        for (size_t i = 0; i < nchange; i++) {
            if (i)
                fputs(", ", out);
            json_string(out, changes[i]);
        }
        fputs("], \"peaks\": [", out);
        for (size_t k = 0; k < r->npeak; k++) {
            fprintf(out, "%s{\"quantity\": ", k ? ", " : "");
            json_string(out, r->peaks[k].quantity);
            fputs(", \"baseline\": ", out);
            json_number(out, r->peaks[k].baseline);
            fputs(", \"changed\": ", out);
            json_number(out, r->peaks[k].changed);
            fputc('}', out);
        }
        fputs("]", out);
        if (r->scenario_id)
            fprintf(out, ", \"scenario_id\": %lld", r->scenario_id);
        fputs("}\n", out);
    } else {
        fprintf(out, "trial %lld, peaks over frames %zu..%zu (%s); changes:", r->trial_id, r->frame_from,
                r->frame_to - 1, r->cycle_window ? "the pitch cycle FC..MIR" : "the whole trial");
        for (size_t i = 0; i < nchange; i++)
            fprintf(out, " %s", changes[i]);
        fprintf(out, "\n%-40s %12s %12s %12s\n", "peak moment (N m; N for trunk_x/y/z)", "baseline", "changed",
                "difference");
        for (size_t k = 0; k < r->npeak; k++) {
            const explore_whatif_peak *p = &r->peaks[k];
            fprintf(out, "%-40s ", p->quantity);
            text_number(out, "%12.3f", p->baseline);
            fputc(' ', out);
            text_number(out, "%12.3f", p->changed);
            fputc(' ', out);
            text_number(out, "%12.3f", p->changed - p->baseline);
            fputc('\n', out);
        }
        if (r->scenario_id)
            fprintf(out, "saved as scenario %lld (%s)\n", r->scenario_id, save);
    }
    explore_whatif_free(r);
    return PL_OK;
}

/* ---- simulate ------------------------------------------------------------------------------- */

/* --frames A:B into the options' range. */
static int frames_opt(const char *text, size_t *from, size_t *to, pl_err *err)
{
    *from = *to = 0;
    return text ? explore_parse_frames(text, from, to, err) : PL_OK;
}

int cmd_simulate(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial, *free_c, *lock, *mass_lb, *mass_kg, *rtol, *atol, *stepper, *steps, *set_name, *frames, *q0,
        *qd0;
    const char *sw[EXPLORE_MAX_SWITCHES];
    size_t nsw = 0;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    struct { const char *name; const char **v; } opt[] = {
        {"--trial", &trial}, {"--free", &free_c}, {"--lock", &lock}, {"--mass-lb", &mass_lb},
        {"--mass-kg", &mass_kg}, {"--rtol", &rtol}, {"--atol", &atol}, {"--stepper", &stepper},
        {"--max-steps", &steps}, {"--muscle-set", &set_name}, {"--frames", &frames}, {"--q0", &q0},
        {"--qdot0", &qd0},
    };
    int rc = PL_OK;
    for (size_t k = 0; k < sizeof opt / sizeof opt[0] && !rc; k++)
        rc = take(&argc, argv, opt[k].name, opt[k].v, err);
    if (!rc)
        rc = take_all(&argc, argv, "--switch", sw, EXPLORE_MAX_SWITCHES, &nsw, err);
    if (!rc)
        rc = finish(argc, argv, "simulate", trial, err);
    explore_simulate_opts o = {.free_coords = free_c, .locked_coords = lock, .switches = sw, .nswitch = nsw,
                          .rtol = NAN, .atol = NAN, .stepper = stepper, .muscle_set = set_name, .initial_q = q0,
                          .initial_qdot = qd0, .store = 1};
    if (!rc)
        rc = cmd_cli_parse_id("--trial", trial, &o.trial_id, err);
    if (!rc && !free_c)
        rc = pl_fail(err, PL_EUSAGE, "simulate needs --free COORD[,COORD...], e.g. --free elbow_flexion");
    if (!rc && mass_lb && mass_kg)
        rc = pl_fail(err, PL_EUSAGE, "give --mass-lb or --mass-kg, not both");
    if (!rc && mass_lb && !(rc = cmd_cli_parse_double("--mass-lb", mass_lb, &o.load_mass_kg, err)))
        o.load_mass_kg *= LB_KG;
    if (!rc && mass_kg)
        rc = cmd_cli_parse_double("--mass-kg", mass_kg, &o.load_mass_kg, err);
    if (!rc && rtol)
        rc = cmd_cli_parse_double("--rtol", rtol, &o.rtol, err);
    if (!rc && atol)
        rc = cmd_cli_parse_double("--atol", atol, &o.atol, err);
    if (!rc && steps)
        rc = cmd_cli_parse_size("--max-steps", steps, &o.max_steps, err);
    if (!rc)
        rc = frames_opt(frames, &o.frame_from, &o.frame_to, err);
    if (rc)
        return rc;
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err)))
        return rc;
    explore_simulate_result *r = NULL;
    rc = explore_simulate(db, &o, &r, err);
    db_close(db);
    if (rc)
        return rc;
    FILE *out = ctx->out;
    if (json) {
        fprintf(out, "{\"trial\": %lld, \"simulation_id\": %lld, \"frame_from\": %zu, \"frame_to\": %zu, \"time_s\": ",
                r->trial_id, r->simulation_id, r->frame_from, r->frame_to);
        json_array(out, r->time, r->frames);
        fputs(", \"coords\": [", out);
        for (size_t k = 0; k < r->ncoord; k++) {
            const explore_simulate_coord *c = &r->coord[k];
            fprintf(out, "%s{\"coord\": ", k ? ", " : "");
            json_string(out, c->name);
            fputs(", \"pearson_r\": ", out);
            json_number(out, c->pearson_r);
            fputs(", \"rms\": ", out);
            json_number(out, c->rms);
            fputs(", \"simulated\": ", out);
            json_array(out, c->simulated, r->frames);
            fputs(", \"measured\": ", out);
            json_array(out, c->measured, r->frames);
            fputc('}', out);
        }
        fputs("]}\n", out);
    } else {
        fprintf(out, "simulation %lld of trial %lld, frames %zu..%zu (%zu)\n", r->simulation_id, r->trial_id,
                r->frame_from, r->frame_to - 1, r->frames);
        fprintf(out, "%-26s %10s %14s\n", "free coordinate", "Pearson r", "RMS error");
        for (size_t k = 0; k < r->ncoord; k++) {
            const explore_simulate_coord *c = &r->coord[k];
            int trans = !strncmp(c->name, "trunk_x", 7) || !strncmp(c->name, "trunk_y", 7) ||
                        !strncmp(c->name, "trunk_z", 7);
            fprintf(out, "%-26s %10.4f %10.4f %-3s\n", c->name, c->pearson_r,
                    trans ? c->rms : c->rms * 180.0 / M_PI, trans ? "m" : "deg");
        }
        for (size_t k = 0; k < r->nswitch; k++) {
            const char *what = k < nsw ? sw[k] : "of the muscle set";
            if (isfinite(r->switch_time[k]))
                fprintf(out, "switch %zu (%s) fired at t = %.4f s\n", k + 1, what, r->switch_time[k]);
            else
                fprintf(out, "switch %zu (%s) never fired\n", k + 1, what);
        }
    }
    explore_simulate_free(r);
    return PL_OK;
}

/* ---- calibrate ------------------------------------------------------------------------------ */

int cmd_calibrate(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial, *name, *muscles, *fields, *target, *free_c, *map, *mvc, *window, *factor, *iters, *set_name,
        *frames, *rtol, *atol;
    struct { const char *name; const char **v; } opt[] = {
        {"--trial", &trial}, {"--name", &name}, {"--muscles", &muscles}, {"--fields", &fields},
        {"--target", &target}, {"--free", &free_c}, {"--map", &map}, {"--mvc-trial", &mvc},
        {"--window", &window}, {"--bound-factor", &factor}, {"--max-iter", &iters},
        {"--muscle-set", &set_name}, {"--frames", &frames}, {"--rtol", &rtol}, {"--atol", &atol},
    };
    const char *sw[EXPLORE_MAX_SWITCHES];
    size_t nsw = 0;
    int rc = PL_OK;
    for (size_t k = 0; k < sizeof opt / sizeof opt[0] && !rc; k++)
        rc = take(&argc, argv, opt[k].name, opt[k].v, err);
    if (!rc)
        rc = take_all(&argc, argv, "--switch", sw, EXPLORE_MAX_SWITCHES, &nsw, err);
    if (!rc)
        rc = finish(argc, argv, "calibrate", trial, err);
    explore_calibrate_opts o = {.name = name, .muscles = muscles, .fields = fields, .free_coords = free_c, .map = map,
                          .switches = sw, .nswitch = nsw, .rtol = NAN, .atol = NAN, .muscle_set = set_name};
    if (!rc)
        rc = cmd_cli_parse_id("--trial", trial, &o.trial_id, err);
    if (!rc && !name)
        rc = pl_fail(err, PL_EUSAGE, "calibrate needs --name SET: the fitted constants are stored under it");
    if (!rc && target && strcmp(target, "motion") && strcmp(target, "emg"))
        rc = pl_fail(err, PL_EUSAGE, "--target takes motion or emg, not \"%s\"", target);
    o.target_emg = target && !strcmp(target, "emg");
    if (!rc && !o.target_emg && (map || mvc || window))
        rc = pl_fail(err, PL_EUSAGE, "--map, --mvc-trial and --window belong to --target emg");
    if (!rc && o.target_emg && free_c)
        rc = pl_fail(err, PL_EUSAGE, "--free belongs to --target motion");
    if (!rc && mvc)
        rc = cmd_cli_parse_id("--mvc-trial", mvc, &o.mvc_trial_id, err);
    if (!rc && window)
        rc = cmd_cli_parse_size("--window", window, &o.window, err);
    if (!rc && factor)
        rc = cmd_cli_parse_double("--bound-factor", factor, &o.bound_factor, err);
    if (!rc && factor && !(o.bound_factor > 1))
        rc = pl_fail(err, PL_EUSAGE, "--bound-factor must be > 1, not %s", factor);
    if (!rc && iters)
        rc = cmd_cli_parse_size("--max-iter", iters, &o.max_iter, err);
    if (!rc && rtol)
        rc = cmd_cli_parse_double("--rtol", rtol, &o.rtol, err);
    if (!rc && atol)
        rc = cmd_cli_parse_double("--atol", atol, &o.atol, err);
    if (!rc)
        rc = frames_opt(frames, &o.frame_from, &o.frame_to, err);
    if (rc)
        return rc;
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err)))
        return rc;
    explore_calibrate_result *r = NULL;
    rc = explore_calibrate(db, &o, &r, err);
    db_close(db);
    if (rc)
        return rc;
    FILE *out = ctx->out;
    fprintf(out, "muscle set \"%s\" (id %lld): %zu iterations, cost %.6g -> %.6g, rms residual %.6g over %zu\n", name,
            r->set_id, r->iterations, r->initial_cost, r->cost, r->rms, r->nresid);
    fprintf(out, "%-26s %14s %14s %14s\n", "constant", "initial", "fitted", "std. error");
    for (size_t k = 0; k < r->nparam; k++)
        fprintf(out, "%-26s %14.6g %14.6g %14.6g%s\n", r->param[k], r->initial[k], r->value[k], r->se[k],
                r->at_bound[k] ? "  (at a bound)" : "");
    fprintf(out, "use it: pitchlab param set muscle_set %s && pitchlab compute\n", name);
    free(r);
    return PL_OK;
}

/* ---- emg ------------------------------------------------------------------------------------ */

int cmd_emg(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial, *map, *mvc, *window, *gain, *set_name, *frames;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    struct { const char *name; const char **v; } opt[] = {
        {"--trial", &trial}, {"--map", &map}, {"--mvc-trial", &mvc}, {"--window", &window},
        {"--gain", &gain}, {"--muscle-set", &set_name}, {"--frames", &frames},
    };
    int rc = PL_OK;
    for (size_t k = 0; k < sizeof opt / sizeof opt[0] && !rc; k++)
        rc = take(&argc, argv, opt[k].name, opt[k].v, err);
    if (!rc)
        rc = finish(argc, argv, "emg", trial, err);
    explore_emg_opts o = {.map = map, .gain = NAN, .muscle_set = set_name, .store = 1};
    if (!rc)
        rc = cmd_cli_parse_id("--trial", trial, &o.trial_id, err);
    if (!rc && mvc)
        rc = cmd_cli_parse_id("--mvc-trial", mvc, &o.mvc_trial_id, err);
    if (!rc && window)
        rc = cmd_cli_parse_size("--window", window, &o.window, err);
    if (!rc && gain)
        rc = cmd_cli_parse_double("--gain", gain, &o.gain, err);
    if (!rc)
        rc = frames_opt(frames, &o.frame_from, &o.frame_to, err);
    if (rc)
        return rc;
    sqlite3 *db;
    if ((rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err)))
        return rc;
    explore_emg_result *r = NULL;
    rc = explore_emg(db, &o, &r, err);
    db_close(db);
    if (rc)
        return rc;
    FILE *out = ctx->out;
    if (json) {
        fprintf(out, "{\"trial\": %lld, \"frame_from\": %zu, \"frame_to\": %zu, \"window\": %zu, \"gain\": ",
                r->trial_id, r->frame_from, r->frame_to, r->window);
        json_number(out, r->gain);
        fputs(", \"muscles\": [", out);
        for (size_t k = 0; k < r->nmuscle; k++) {
            const explore_emg_muscle *m = &r->m[k];
            fprintf(out, "%s{\"muscle\": ", k ? ", " : "");
            json_string(out, m->muscle);
            fputs(", \"channel\": ", out);
            json_string(out, m->channel);
            fputs(", \"coord\": ", out);
            json_string(out, m->coord);
            fputs(", \"mvc_max\": ", out);
            json_number(out, m->mvc_max);
            fputs(", \"pearson_r\": ", out);
            json_number(out, m->pearson_r);
            fprintf(out, ", \"npair\": %zu}", m->npair);
        }
        fputs("]}\n", out);
    } else {
        fprintf(out, "trial %lld, frames %zu..%zu, RMS window %zu samples, gain %g N/cm^2\n", r->trial_id,
                r->frame_from, r->frame_to - 1, r->window, r->gain);
        fprintf(out, "%-18s %-12s %-24s %10s %8s\n", "muscle", "channel", "moment on", "Pearson r", "frames");
        for (size_t k = 0; k < r->nmuscle; k++) {
            const explore_emg_muscle *m = &r->m[k];
            fprintf(out, "%-18s %-12s %-24s ", m->muscle, m->channel, m->coord);
            text_number(out, "%10.4f", m->pearson_r);
            fprintf(out, " %8zu\n", m->npair);
        }
    }
    explore_emg_free(r);
    return PL_OK;
}
