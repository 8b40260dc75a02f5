/* cmd_synth.c - `pitchlab synth`: the synthetic pitching cohort (src/synth/synth.h)
 * written to a folder as a lab would hand it over: C3D files, subjects.csv, trials.csv, and
 * the ground truth beside them.  CLI glue only: parse, call synth_cohort_write, report. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cmd/cli.h"
#include "synth/synth.h"

/* A whole number from lo to hi, or PL_EUSAGE naming the option. */
static int take_count(int *argc, char **argv, const char *name, long lo, long hi, long *value, pl_err *err)
{
    const char *s = NULL;
    int found = cmd_cli_take_value(argc, argv, name, &s, err);
    if (found < 0)
        return PL_EUSAGE;
    if (!found)
        return PL_OK;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (!*s || *end || errno || v < lo || v > hi)
        return pl_fail(err, PL_EUSAGE, "%s takes a whole number from %ld to %ld, not \"%s\"", name, lo, hi, s);
    *value = v;
    return PL_OK;
}

int cmd_synth(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    synth_options o;
    synth_options_default(&o);
    const char *dir = NULL, *types = NULL, *seed = NULL, *noise = NULL, *cb_lean = NULL, *mer_lean = NULL;
    long pitchers = (long)o.n_pitchers, pitches = (long)o.pitches, threads = 0;
    o.subject_prefix = cmd_cli_take_flag(&argc, argv, "--subject-prefix");
    o.emg = cmd_cli_take_flag(&argc, argv, "--emg");
    o.c3d_events = cmd_cli_take_flag(&argc, argv, "--c3d-events");
    int no_gaps = cmd_cli_take_flag(&argc, argv, "--no-gaps");
    int rc = PL_OK;
    if (cmd_cli_take_value(&argc, argv, "--out", &dir, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--pitch-types", &types, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--seed", &seed, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--noise-mm", &noise, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--design-cb-lean", &cb_lean, err) < 0 ||
        cmd_cli_take_value(&argc, argv, "--design-mer-per-lean", &mer_lean, err) < 0)
        return PL_EUSAGE;
    if ((cb_lean && (rc = cmd_cli_parse_double("--design-cb-lean", cb_lean, &o.design_cb_lean_deg, err))) ||
        (mer_lean && (rc = cmd_cli_parse_double("--design-mer-per-lean", mer_lean, &o.design_mer_per_lean, err))))
        return rc;
    if ((rc = take_count(&argc, argv, "--pitchers", 1, 999, &pitchers, err)) ||
        (rc = take_count(&argc, argv, "--pitches", 1, 99, &pitches, err)) ||
        (rc = take_count(&argc, argv, "--jobs", 1, 256, &threads, err)))
        return rc;
    if ((rc = cmd_cli_no_more_options(argc, argv, "synth", err)))
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "synth takes options only, not \"%s\" (see: pitchlab help synth)", argv[1]);
    if (!dir)
        return pl_fail(err, PL_EUSAGE, "synth needs --out DIR (see: pitchlab help synth)");
    o.n_pitchers = (size_t)pitchers;
    o.pitches = (size_t)pitches;
    o.threads = (int)threads;
    if (no_gaps)
        o.gap_probability = 0.0;
    synth_error se;
    if (types && synth_pitch_types_parse(types, &o.type_mask, &se) != SYNTH_OK)
        return pl_fail(err, PL_EUSAGE, "%s", se.message);
    if (seed) {
        char *end;
        errno = 0;
        unsigned long long v = strtoull(seed, &end, 10);
        if (!*seed || *end || errno || seed[0] == '-')
            return pl_fail(err, PL_EUSAGE, "--seed takes a whole number >= 0, not \"%s\"", seed);
        o.seed = (uint64_t)v;
    }
    if (noise) {
        char *end;
        double v = strtod(noise, &end);
        if (!*noise || *end || !(v >= 0.0 && v <= 10.0))
            return pl_fail(err, PL_EUSAGE, "--noise-mm takes a number from 0 to 10, not \"%s\"", noise);
        o.noise_m = v / 1000.0;
    }
    synth_cohort *c;
    if (synth_cohort_alloc(&o, &c, &se) != SYNTH_OK)
        return pl_fail(err, PL_EUSAGE, "%s", se.message);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    synth_summary sum;
    rc = synth_cohort_write(c, dir, &sum, &se);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    size_t left = 0;
    for (size_t i = 0; i < synth_cohort_npitchers(c); i++)
        left += (size_t)synth_cohort_pitcher(c, i)->left;
    synth_cohort_free(c);
    if (rc != SYNTH_OK)
        return pl_fail(err, rc == SYNTH_E_NOMEM ? PL_ENOMEM : PL_EIO, "%s", se.message);
    double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    fprintf(ctx->out,
            "wrote %zu pitchers (%zu left-handed): %zu pitches and %zu model trials (%.1f MB of C3D) in %.1f s to %s\n"
            "next: pitchlab import subjects %s/subjects.csv && pitchlab import trials %s/trials.csv && "
            "pitchlab import c3d %s\n",
            sum.pitchers, left, sum.pitch_trials, sum.model_trials, (double)sum.c3d_bytes / 1e6, secs, dir, dir,
            dir, dir);
    return PL_OK;
}
