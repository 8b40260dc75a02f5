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

/* One option of an explorer command: how its value is read and where it goes.  *text gets
 * the value as given (NULL when absent); a number or a frame range goes to value (and value2,
 * the range's end), written only when the option is given; a repeatable option (OPT_LIST)
 * takes every occurrence, in order and at most cap, into the array text points at, and their
 * count into value (size_t). */
typedef enum { OPT_TEXT, OPT_ID, OPT_SIZE, OPT_DOUBLE, OPT_FRAMES, OPT_LIST } opt_kind;
typedef struct opt {
    const char *name;
    opt_kind kind;
    const char **text;
    void *value, *value2;  /* OPT_ID long long, OPT_SIZE size_t, OPT_DOUBLE double, OPT_FRAMES size_t and size_t */
    size_t cap;
} opt;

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

/* Parses command cmd's options (flags taken beforehand): takes the single-valued ones in
 * table order, then the repeatable ones; refuses unknown options, arguments and a missing
 * --trial; then reads the numbers and ranges, in table order. */
static int parse_options(int argc, char **argv, const char *cmd, const opt *o, size_t n, pl_err *err)
{
    int rc = PL_OK;
    const char *trial = NULL;
    for (size_t k = 0; k < n && !rc; k++)
        if (o[k].kind != OPT_LIST) {
            *o[k].text = NULL;
            rc = cmd_cli_take_value(&argc, argv, o[k].name, o[k].text, err) < 0 ? PL_EUSAGE : PL_OK;
            if (!strcmp(o[k].name, "--trial"))
                trial = *o[k].text;
        }
    for (size_t k = 0; k < n && !rc; k++)
        if (o[k].kind == OPT_LIST)
            rc = take_all(&argc, argv, o[k].name, o[k].text, o[k].cap, o[k].value, err);
    if (!rc)
        rc = cmd_cli_no_more_options(argc, argv, cmd, err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "%s takes no arguments, not \"%s\" (see: pitchlab help %s)", cmd, argv[1], cmd);
    if (!trial)
        return pl_fail(err, PL_EUSAGE, "%s needs --trial ID (see: pitchlab help %s)", cmd, cmd);
    for (size_t k = 0; k < n && !rc; k++) {
        if (o[k].kind == OPT_TEXT || o[k].kind == OPT_LIST)
            continue;
        const char *t = *o[k].text;
        if (!t)
            continue;
        if (o[k].kind == OPT_ID)
            rc = cmd_cli_parse_id(o[k].name, t, o[k].value, err);
        else if (o[k].kind == OPT_SIZE)
            rc = cmd_cli_parse_size(o[k].name, t, o[k].value, err);
        else if (o[k].kind == OPT_DOUBLE)
            rc = cmd_cli_parse_double(o[k].name, t, o[k].value, err);
        else
            rc = explore_parse_frames(t, o[k].value, o[k].value2, err);
    }
    return rc;
}

#define NOPT(a) (sizeof(a) / sizeof(a)[0])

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
    const char *trial = NULL, *save = NULL, *changes[EXPLORE_MAX_CHANGES];
    size_t nchange = 0;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    explore_whatif_opts o = {.changes = changes};
    const opt spec[] = {
        {"--trial", OPT_ID, &trial, &o.trial_id, NULL, 0},
        {"--save", OPT_TEXT, &save, NULL, NULL, 0},
        {"--muscle-set", OPT_TEXT, &o.muscle_set, NULL, NULL, 0},
        {"--set", OPT_LIST, changes, &nchange, NULL, EXPLORE_MAX_CHANGES},
    };
    int rc = parse_options(argc, argv, "whatif", spec, NOPT(spec), err);
    if (!rc && nchange == 0)
        rc = pl_fail(err, PL_EUSAGE, "whatif needs at least one --set CHANGE, e.g. --set 'trunk_lean+=10deg'");
    o.nchange = nchange;
    o.save_name = save;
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

int cmd_simulate(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *trial = NULL, *mass_lb = NULL, *mass_kg = NULL, *rtol = NULL, *atol = NULL, *steps = NULL,
               *frames = NULL;
    const char *sw[EXPLORE_MAX_SWITCHES];
    size_t nsw = 0;
    double lb = 0;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    explore_simulate_opts o = {.switches = sw, .rtol = NAN, .atol = NAN, .store = 1};
    const opt spec[] = {
        {"--trial", OPT_ID, &trial, &o.trial_id, NULL, 0},
        {"--free", OPT_TEXT, &o.free_coords, NULL, NULL, 0},
        {"--lock", OPT_TEXT, &o.locked_coords, NULL, NULL, 0},
        {"--mass-lb", OPT_DOUBLE, &mass_lb, &lb, NULL, 0},
        {"--mass-kg", OPT_DOUBLE, &mass_kg, &o.load_mass_kg, NULL, 0},
        {"--rtol", OPT_DOUBLE, &rtol, &o.rtol, NULL, 0},
        {"--atol", OPT_DOUBLE, &atol, &o.atol, NULL, 0},
        {"--stepper", OPT_TEXT, &o.stepper, NULL, NULL, 0},
        {"--max-steps", OPT_SIZE, &steps, &o.max_steps, NULL, 0},
        {"--muscle-set", OPT_TEXT, &o.muscle_set, NULL, NULL, 0},
        {"--frames", OPT_FRAMES, &frames, &o.frame_from, &o.frame_to, 0},
        {"--q0", OPT_TEXT, &o.initial_q, NULL, NULL, 0},
        {"--qdot0", OPT_TEXT, &o.initial_qdot, NULL, NULL, 0},
        {"--switch", OPT_LIST, sw, &nsw, NULL, EXPLORE_MAX_SWITCHES},
    };
    int rc = parse_options(argc, argv, "simulate", spec, NOPT(spec), err);
    if (!rc && !o.free_coords)
        rc = pl_fail(err, PL_EUSAGE, "simulate needs --free COORD[,COORD...], e.g. --free elbow_flexion");
    if (!rc && mass_lb && mass_kg)
        rc = pl_fail(err, PL_EUSAGE, "give --mass-lb or --mass-kg, not both");
    if (mass_lb)
        o.load_mass_kg = lb * LB_KG;
    o.nswitch = nsw;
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
    const char *trial = NULL, *name = NULL, *target = NULL, *free_c = NULL, *map = NULL, *mvc = NULL, *window = NULL,
               *factor = NULL, *iters = NULL, *frames = NULL, *rtol = NULL, *atol = NULL;
    const char *sw[EXPLORE_MAX_SWITCHES];
    size_t nsw = 0;
    explore_calibrate_opts o = {.switches = sw, .rtol = NAN, .atol = NAN};
    const opt spec[] = {
        {"--trial", OPT_ID, &trial, &o.trial_id, NULL, 0},
        {"--name", OPT_TEXT, &name, NULL, NULL, 0},
        {"--muscles", OPT_TEXT, &o.muscles, NULL, NULL, 0},
        {"--fields", OPT_TEXT, &o.fields, NULL, NULL, 0},
        {"--target", OPT_TEXT, &target, NULL, NULL, 0},
        {"--free", OPT_TEXT, &free_c, NULL, NULL, 0},
        {"--map", OPT_TEXT, &map, NULL, NULL, 0},
        {"--mvc-trial", OPT_ID, &mvc, &o.mvc_trial_id, NULL, 0},
        {"--window", OPT_SIZE, &window, &o.window, NULL, 0},
        {"--bound-factor", OPT_DOUBLE, &factor, &o.bound_factor, NULL, 0},
        {"--max-iter", OPT_SIZE, &iters, &o.max_iter, NULL, 0},
        {"--muscle-set", OPT_TEXT, &o.muscle_set, NULL, NULL, 0},
        {"--frames", OPT_FRAMES, &frames, &o.frame_from, &o.frame_to, 0},
        {"--rtol", OPT_DOUBLE, &rtol, &o.rtol, NULL, 0},
        {"--atol", OPT_DOUBLE, &atol, &o.atol, NULL, 0},
        {"--switch", OPT_LIST, sw, &nsw, NULL, EXPLORE_MAX_SWITCHES},
    };
    int rc = parse_options(argc, argv, "calibrate", spec, NOPT(spec), err);
    o.name = name;
    o.free_coords = free_c;
    o.map = map;
    o.nswitch = nsw;
    if (!rc && !name)
        rc = pl_fail(err, PL_EUSAGE, "calibrate needs --name SET: the fitted constants are stored under it");
    if (!rc && target && strcmp(target, "motion") && strcmp(target, "emg"))
        rc = pl_fail(err, PL_EUSAGE, "--target takes motion or emg, not \"%s\"", target);
    o.target_emg = target && !strcmp(target, "emg");
    if (!rc && !o.target_emg && (map || mvc || window))
        rc = pl_fail(err, PL_EUSAGE, "--map, --mvc-trial and --window belong to --target emg");
    if (!rc && o.target_emg && free_c)
        rc = pl_fail(err, PL_EUSAGE, "--free belongs to --target motion");
    if (!rc && factor && !(o.bound_factor > 1))
        rc = pl_fail(err, PL_EUSAGE, "--bound-factor must be > 1, not %s", factor);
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
    const char *trial = NULL, *mvc = NULL, *window = NULL, *gain = NULL, *frames = NULL;
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    explore_emg_opts o = {.gain = NAN, .store = 1};
    const opt spec[] = {
        {"--trial", OPT_ID, &trial, &o.trial_id, NULL, 0},
        {"--map", OPT_TEXT, &o.map, NULL, NULL, 0},
        {"--mvc-trial", OPT_ID, &mvc, &o.mvc_trial_id, NULL, 0},
        {"--window", OPT_SIZE, &window, &o.window, NULL, 0},
        {"--gain", OPT_DOUBLE, &gain, &o.gain, NULL, 0},
        {"--muscle-set", OPT_TEXT, &o.muscle_set, NULL, NULL, 0},
        {"--frames", OPT_FRAMES, &frames, &o.frame_from, &o.frame_to, 0},
    };
    int rc = parse_options(argc, argv, "emg", spec, NOPT(spec), err);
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
