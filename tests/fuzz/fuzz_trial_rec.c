/* fuzz_trial_rec.c - libFuzzer harness over the step from a decoded C3D file to the rows
 * of a trial (src/ingest/trial_rec.c: ingest_trial_rec_from_mem), file-name fields included.
 *
 * The input's first line is a file name (up to 200 bytes), matched against Driveline's
 * --name-pattern with the default plausibility ranges; the rest is the C3D file.  Every
 * converted row is walked (markers, analog, events, plates, parameters) so that a count
 * that disagrees with its array shows up under AddressSanitizer; a failed record must say
 * why.  Crashes and hangs are kept in tests/fuzz/regress/trial_rec and replayed by
 * test_fuzz_replay. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "ingest/ingest_int.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static volatile size_t trial_rec_sink;
static volatile double trial_rec_sum;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *nl = memchr(data, '\n', size < 201 ? size : 201);
    if (!nl)
        return 0;
    char path[256];
    snprintf(path, sizeof path, "/fuzz/%.*s.c3d", (int)(nl - data), (const char *)data);
    if (memchr(data, '\0', (size_t)(nl - data)))
        return 0;
    /* The pattern and the marker map are the same for every input: built once (they are
     * only read), not per execution, where building the map was a quarter of the time. */
    static names_pattern *pattern;
    static names_map *map;
    if (!pattern) {
        names_error e;
        if (names_pattern_compile("{pitcher}_{session}_{height_in}_{weight_lb}_{pitch}_{type}_{speed}", &pattern, &e) !=
                NAMES_OK ||
            names_map_default(&map) != NAMES_OK)
            __builtin_trap();
    }
    /* The defaults of schema/010_plausibility.sql. */
    const qty_ranges rg = {.min = {1.0, 30, 0.03, 0.03, 0.005, 5, 5}, .max = {2.5, 250, 0.15, 0.12, 2.5, 50, 100}};
    size_t off = (size_t)(nl - data) + 1;
    ingest_trial_rec *r = ingest_trial_rec_from_mem(path, data + off, size - off, map, pattern, &rg);
    if (!r)
        return 0;
    size_t acc = 0;
    double sum = 0; /* the samples' values, read so that a short array shows */
    if (r->status == INGEST_TRIAL_REC_FAILED) {
        if (!r->error[0])
            __builtin_trap();
    } else {
        for (size_t i = 0; i < r->n_markers; i++) {
            const ingest_trial_rec_marker *m = &r->markers[i];
            acc += strlen(m->label) + strlen(m->bare_label) + m->n_valid;
            if (m->n_valid > r->frames)
                __builtin_trap();
            for (size_t f = 0; f < r->frames; f++)
                sum += (double)m->samples[4 * f + 3] + m->cameras[f];
        }
        for (size_t i = 0; i < r->n_analog; i++)
            for (size_t k = 0; k < r->analog[i].n_samples; k++)
                sum += r->analog[i].samples[k];
        for (size_t i = 0; i < r->n_events; i++)
            if (r->events[i].frame >= (long long)r->frames)
                __builtin_trap(); /* an event frame lies inside the trial or is -1 */
        for (size_t i = 0; i < r->n_plates; i++)
            acc += strlen(r->plates[i].corners) + strlen(r->plates[i].channels);
        for (size_t i = 0; i < r->n_params; i++)
            acc += strlen(r->params[i].value) + strlen(r->params[i].dims);
        if (r->naming.pitcher)
            acc += strlen(r->naming.pitcher);
    }
    trial_rec_sink = acc;
    trial_rec_sum = sum;
    ingest_trial_rec_free(r);
    return 0;
}
