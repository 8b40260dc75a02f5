/* test_c3d.c - the C3D reader (importers/c3d.c) against the shared corpus and closed forms.
 *
 * Every file under ../shared/data/c3d (found at run time, recursively) is read and compared
 * with its ezc3d reference dump <file>.ref.json: the raw header words, the header values,
 * every parameter the file holds, the listed point frames, the per-point invalid counts and
 * the first ten analog samples.  ezc3d departs from the C3D spec in known ways, and this
 * reader follows the spec; each deliberate deviation is listed in `deviations` below (per
 * file) or in a comment where the comparison is adapted.  The adaptations that apply to
 * every file:
 *   - residual: only its sign (valid or missing) is compared (the references'
 *     residual_caveat: ezc3d reads the wrong byte or half-word);
 *   - analog: ezc3d subtracts |OFFSET|, the spec OFFSET; the expected value is corrected;
 *     channels beyond a short ANALOG:SCALE (ezc3d reads past it) are skipped;
 *   - header event display flags: ezc3d packs two per 16-bit value; byte i is compared;
 *   - parameters: ezc3d lists a scalar as dimensions [1], invents defaults the file does
 *     not hold (ignored unless the file holds them), rewrites POINT:FRAMES to its frame
 *     count (compared as n_frames), and keeps the last of repeated records, as this
 *     reader's lookups do; this reader also finds records that run past the declared
 *     parameter blocks but stop before the data (FP1, golfswing1), which the dumper's
 *     walk misses, so it may hold more records, never fewer;
 *   - strings: references keep trailing blanks and escape bytes >= 0x80 as Latin-1;
 *     this reader trims trailing blanks, and its bytes are compared as Latin-1.  Synthetic files built here by an independent
 * little writer check what the corpus does not have (residual and camera bits, LABELS2,
 * point kinds, subjects, force plates, more than 65,535 frames, events).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <cjson/cJSON.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "c3d.h"
#include "c3d_dump.h"
#include "c3d_testfile.h"
#include "testutil.h"

/* ---- helpers ------------------------------------------------------------------------------ */

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long sz = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)sz + 1);
    if (b && fread(b, 1, (size_t)sz, f) != (size_t)sz) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (b) {
        b[sz] = 0;
        if (n)
            *n = (size_t)sz;
    }
    return b;
}

typedef struct { char **v; size_t n, cap; } strlist;

static void list_add(strlist *l, const char *s)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 64;
        l->v = realloc(l->v, l->cap * sizeof *l->v);
        assert_non_null(l->v);
    }
    l->v[l->n++] = strdup(s);
}

static int ends_with_c3d(const char *s)
{
    size_t n = strlen(s);
    return n > 4 && (strcmp(s + n - 4, ".c3d") == 0 || strcmp(s + n - 4, ".C3D") == 0);
}

static void find_c3d(const char *dir, strlist *out)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char p[4096];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(p, &st) != 0)
            continue;
        if (S_ISDIR(st.st_mode))
            find_c3d(p, out);
        else if (ends_with_c3d(e->d_name))
            list_add(out, p);
    }
    closedir(d);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void list_free(strlist *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
}

/* Latin-1 bytes to UTF-8: the references escape bytes >= 0x80 as \u00XX. */
static void latin1_to_utf8(const char *s, char *out, size_t n)
{
    size_t k = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p && k + 3 < n; p++) {
        if (*p < 0x80)
            out[k++] = (char)*p;
        else {
            out[k++] = (char)(0xC0 | (*p >> 6));
            out[k++] = (char)(0x80 | (*p & 0x3F));
        }
    }
    out[k] = 0;
}

/* Reference strings keep their trailing blanks and NULs; this reader removes them. */
static void rtrim_copy(const char *s, char *out, size_t n)
{
    snprintf(out, n, "%s", s);
    size_t k = strlen(out);
    while (k > 0 && (out[k - 1] == ' ' || out[k - 1] == '\t' || out[k - 1] == '\r'
                     || out[k - 1] == '\n'))
        out[--k] = 0;
}

static int close_enough(double ours, double ref, double rel, double abs_tol)
{
    if (isnan(ours) && isnan(ref))
        return 1;
    return fabs(ours - ref) <= abs_tol + rel * fabs(ref);
}

static int g_fail;  /* mismatches in the current file */
static char g_file[512];

__attribute__((format(printf, 1, 2)))
static void mismatch(const char *fmt, ...)
{
    if (g_fail < 8) {
        va_list ap;
        va_start(ap, fmt);
        fprintf(stderr, "MISMATCH %s: ", g_file);
        vfprintf(stderr, fmt, ap);
        fputc('\n', stderr);
        va_end(ap);
    }
    g_fail++;
}

static double jnum(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static const char *jstr(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsString(v) ? v->valuestring : "";
}

/* ---- deliberate deviations from the references -------------------------------------- */

/* Each entry: file (relative to the corpus) and what is not compared there, with why.
 * Keys: "point_rate", "analog_rate", "frames", "points", "data", "analog", "residual",
 * "scale", "params" (named parameter), "events". */
typedef struct { const char *file; const char *what; const char *why; } deviation;
static const deviation deviations[] = {
    /* ezc3d takes the rate from POINT:RATE even when it is 0; the spec's header word 11-12
     * is a valid rate and this reader falls back on it (c3d.h rule "Point rate"). */
    {"ezc3d-testfiles/Kistler.c3d", "point_rate", "POINT:RATE 0, header 60 Hz used"},
    /* ezc3d reports 0 frames, 0 points when the parameter section is empty; this reader
     * decodes the 701 frames of 40 points that the header declares and the data holds. */
    {"c3dio/phasespace_sample.c3d", "frames", "no parameters: header counts used"},
    {"c3dio/phasespace_sample.c3d", "points", "no parameters: header counts used"},
    {"c3dio/phasespace_sample.c3d", "point_rate", "no parameters: header rate used"},
    /* ANALOG:RATE is absent; ezc3d reports 0 Hz, this reader point rate x samples per
     * frame (c3d.h rule "Analog rate"). */
    {"c3dio/dynamic.C3D", "analog_rate", "ANALOG:RATE absent: point rate x samples used"},
    {"c3dio/standing.C3D", "analog_rate", "ANALOG:RATE absent: point rate x samples used"},
    {"btkdata/561xxa01_anonym.C3D", "analog_rate", "ANALOG:RATE absent: point rate x samples"},
    {"kineticstoolkit/many_analogs.c3d", "analog_rate", "ANALOG:RATE absent: point rate x samples"},
    /* ANALOG:RATE is absent; ezc3d then reports ANALOG:USED 0 and reads frames without the
     * 6 analog values that header word 3 declares, so its frames after the first are
     * shifted (the file size matches word 3 to within a block).  Here the 6 channels are
     * read at point rate x 1. */
    {"c3dio/type1.C3D", "analog", "ezc3d drops the analog channels"},
    {"c3dio/type1.C3D", "frames_after_0", "ezc3d's frames after the first are misaligned"},
    {"c3dio/type1.C3D", "param:ANALOG:USED", "ezc3d rewrites it to 0"},
    /* Header words 3 and 10 agree on 17 analog samples per frame (28 x 17 = 476) and the
     * file size confirms it; ezc3d derives 16 from ANALOG:RATE / POINT:RATE (1000 / 60),
     * so its frames after the first are misaligned.  The first ten analog samples lie in
     * frame 0 and stay comparable. */
    {"c3dio/evart.c3d", "analog_samples", "header words 3 and 10 used: 17"},
    {"c3dio/evart.c3d", "frames_after_0", "ezc3d's frames after the first are misaligned"},
    /* Header word 10 says 10 samples, word 3 160 values = 16 x 10, and the data holds
     * exactly 3969 x 320 bytes; ezc3d uses 1 sample per frame (POINT:RATE is 0) and so
     * reads a tenth of the data.  Its sample k is still the file's k-th 16-value group,
     * so the first ten analog values agree. */
    {"ezc3d-testfiles/Kistler.c3d", "analog_samples", "header's 10 samples per frame used"},
    /* ezc3d, read with ignoreBadFormatting, drops 94 parameter names, the point labels
     * and the analog channels (header word 3 = 20 = ANALOG:USED 20 x 1 here). */
    {"c3dio/BKINtechnologies.c3d", "analog", "ezc3d lax mode drops the analog channels"},
    {"c3dio/BKINtechnologies.c3d", "params", "ezc3d lax mode drops and blanks parameters"},
    {"c3dio/BKINtechnologies.c3d", "points", "ezc3d lax mode: no labels, coordinates 1,1,1"},
};

static int deviates(const char *rel, const char *what)
{
    for (size_t i = 0; i < sizeof deviations / sizeof deviations[0]; i++)
        if (strcmp(deviations[i].file, rel) == 0 && strcmp(deviations[i].what, what) == 0)
            return 1;
    return 0;
}

/* ---- comparisons ---------------------------------------------------------------------------- */

static void check_raw_header(const c3d_file *f, const cJSON *raw, int mips_twin)
{
    const c3d_header *h = c3d_get_header(f);
    struct { const char *k; double ours; } w[] = {
        {"parameter_block", h->param_block}, {"key_0x50", h->key},
        {"processor_byte", h->processor_byte}, {"n_points", h->n_points},
        {"n_analog_samples_per_frame", h->analog_per_frame},
        {"first_frame_1based", h->first_frame}, {"last_frame_1based", h->last_frame},
        {"max_interp_gap", h->max_interp_gap}, {"data_start_block", h->data_start},
        {"analog_subframes_per_frame", h->analog_samples},
        {"n_header_events", h->n_events},
    };
    for (size_t i = 0; i < sizeof w / sizeof w[0]; i++)
        if (jnum(raw, w[i].k) != w[i].ours && !(mips_twin && strcmp(w[i].k, "processor_byte") == 0))
            mismatch("raw header %s: ours %g ref %g", w[i].k, w[i].ours, jnum(raw, w[i].k));
    if (!close_enough(h->scale, jnum(raw, "scale_factor"), 1e-7, 0))
        mismatch("raw header scale");
    if (!close_enough(h->frame_rate, jnum(raw, "frame_rate"), 1e-7, 0))
        mismatch("raw header frame rate");
    if (cJSON_IsTrue(cJSON_GetObjectItem(raw, "events_key_0x3039")) != h->has_4char_events)
        mismatch("raw header event key");
}

/* The set of GROUP:NAME records this reader found equals the dumper's raw walk. */
static void check_raw_names(const c3d_file *f, const cJSON *names)
{
    /* The dumper's walk stops at the declared parameter blocks; this reader follows the
     * chain up to the data start (golfswing's records run past its block count), so it
     * may find more, never fewer. */
    size_t n = (size_t)cJSON_GetArraySize(names);
    size_t np = c3d_param_count(f);
    if (np < n)
        mismatch("raw parameter count: ours %zu ref %zu", np, n);
    const cJSON *it;
    cJSON_ArrayForEach(it, names) {
        char g[128];
        snprintf(g, sizeof g, "%s", it->valuestring);
        char *colon = strchr(g, ':');
        if (!colon)
            continue;
        *colon = 0;
        if (!c3d_param_find(f, g, colon + 1))
            mismatch("parameter %s missing", it->valuestring);
    }
}

static void check_header(const c3d_file *f, const cJSON *hd, const char *rel)
{
    const c3d_info *in = c3d_get_info(f);
    if (!deviates(rel, "frames")) {
        if (jnum(hd, "n_frames") != (double)in->n_frames)
            mismatch("n_frames ours %zu ref %g", in->n_frames, jnum(hd, "n_frames"));
        double first0 = in->first_frame ? in->first_frame - 1.0 : 0.0;
        if (jnum(hd, "first_frame_0based") != first0)
            mismatch("first frame ours %g ref %g", first0, jnum(hd, "first_frame_0based"));
    }
    if (!deviates(rel, "points") && jnum(hd, "n_points") != (double)in->n_points)
        mismatch("n_points ours %zu ref %g", in->n_points, jnum(hd, "n_points"));
    if (!deviates(rel, "analog") && jnum(hd, "n_analog_channels") != (double)in->n_analog)
        mismatch("n_analog ours %zu ref %g", in->n_analog, jnum(hd, "n_analog_channels"));
    if (in->n_analog && !deviates(rel, "analog") && !deviates(rel, "analog_samples")
        && jnum(hd, "analog_samples_per_frame") != (double)in->analog_samples)
        mismatch("analog samples ours %zu ref %g", in->analog_samples,
                 jnum(hd, "analog_samples_per_frame"));
    if (!deviates(rel, "point_rate") && !close_enough(in->point_rate, jnum(hd, "point_rate"), 1e-6, 0))
        mismatch("point rate ours %g ref %g", in->point_rate, jnum(hd, "point_rate"));
    if (in->n_analog && !deviates(rel, "analog_rate") && !deviates(rel, "analog")
        && !close_enough(in->analog_rate, jnum(hd, "analog_rate"), 1e-6, 0))
        mismatch("analog rate ours %g ref %g", in->analog_rate, jnum(hd, "analog_rate"));
    if (!close_enough(in->point_scale, jnum(hd, "scale_factor"), 1e-7, 0))
        mismatch("scale ours %g ref %g", in->point_scale, jnum(hd, "scale_factor"));
    if (strcmp(jstr(hd, "data_format"), in->is_float ? "float" : "int") != 0)
        mismatch("data format");
    const char *proc = in->processor == C3D_PROC_DEC ? "DEC"
                       : in->processor == C3D_PROC_MIPS ? "MIPS" : "INTEL";
    /* MIPS files are compared with the Intel reference of the same trial. */
    if (in->processor != C3D_PROC_MIPS && strcmp(jstr(hd, "processor"), proc) != 0)
        mismatch("processor");
    /* Header events. */
    const cJSON *ev = cJSON_GetObjectItem(hd, "events");
    size_t ne;
    const c3d_event *e = c3d_events(f, &ne);
    size_t nh = 0;
    for (size_t i = 0; i < ne; i++)
        nh += e[i].source == C3D_EVENT_HEADER;
    if (jnum(ev, "count") != (double)nh) {
        mismatch("header events ours %zu ref %g", nh, jnum(ev, "count"));
        return;
    }
    const cJSON *times = cJSON_GetObjectItem(ev, "times");
    const cJSON *labels = cJSON_GetObjectItem(ev, "labels");
    const cJSON *disp = cJSON_GetObjectItem(ev, "display");
    for (size_t i = 0; i < nh; i++) {
        if (!close_enough(e[i].time, cJSON_GetArrayItem(times, (int)i)->valuedouble, 1e-6, 0))
            mismatch("event %zu time", i);
        char want[64];
        rtrim_copy(cJSON_GetArrayItem(labels, (int)i)->valuestring, want, sizeof want);
        if (strcmp(want, e[i].label) != 0)
            mismatch("event %zu label '%s' vs '%s'", i, e[i].label, want);
        /* ezc3d reads the display flags as 16-bit words, two events per value (257 = both
         * bytes 1); the spec stores one byte per event, so byte i is compared. */
        int word = cJSON_GetArrayItem(disp, (int)(i / 2))->valueint;
        int shown = (word >> (8 * (i % 2))) & 0xff;
        if (e[i].display != shown)
            mismatch("event %zu display %d vs %d", i, e[i].display, shown);
    }
}

static void check_params(const c3d_file *f, const cJSON *groups, const cJSON *invented,
                         const char *rel)
{
    const cJSON *g;
    cJSON_ArrayForEach(g, groups) {
        const char *gname = jstr(g, "group");
        const cJSON *p;
        cJSON_ArrayForEach(p, cJSON_GetObjectItem(g, "parameters")) {
            const char *pname = jstr(p, "name");
            char full[160];
            snprintf(full, sizeof full, "%s:%s", gname, pname);
            int inv = 0;
            const cJSON *it;
            cJSON_ArrayForEach(it, invented) inv |= strcmp(it->valuestring, full) == 0;
            const c3d_param *q = c3d_param_find(f, gname, pname);
            /* ezc3d adds defaults the file does not hold (e.g. ANALOG:FORMAT) and the dumper
             * lists them; some are in fact in the file past the declared parameter blocks
             * (FP1, golfswing1), and those this reader finds and compares. */
            if (inv && !q)
                continue;
            char dv[200];
            snprintf(dv, sizeof dv, "param:%s", full);
            if (deviates(rel, dv) || deviates(rel, "params"))
                continue;
            if (!q) {
                mismatch("parameter %s missing", full);
                continue;
            }
            if (strcmp(jstr(p, "type"), c3d_type_name(q->type)) != 0)
                mismatch("%s type %s vs %s", full, c3d_type_name(q->type), jstr(p, "type"));
            const cJSON *dims = cJSON_GetObjectItem(p, "dimensions");
            /* ezc3d lists a scalar (no dimensions in the file) as dimensions [1]. */
            if (q->n_dims == 0 && cJSON_GetArraySize(dims) == 1
                && cJSON_GetArrayItem(dims, 0)->valueint == 1)
                ;
            else if ((size_t)cJSON_GetArraySize(dims) != q->n_dims)
                mismatch("%s n_dims %zu vs %d", full, q->n_dims, cJSON_GetArraySize(dims));
            else
                for (size_t d = 0; d < q->n_dims; d++)
                    if ((size_t)cJSON_GetArrayItem(dims, (int)d)->valueint != q->dims[d])
                        mismatch("%s dim %zu", full, d);
            if (cJSON_IsTrue(cJSON_GetObjectItem(p, "locked")) != q->locked)
                mismatch("%s locked", full);
            if (jnum(p, "n_values") != (double)q->n_values)
                mismatch("%s n_values %zu vs %g", full, q->n_values, jnum(p, "n_values"));
            char want[1024], ours[1024];
            rtrim_copy(jstr(p, "description"), want, sizeof want);
            latin1_to_utf8(q->description, ours, sizeof ours);
            if (strcmp(want, ours) != 0)
                mismatch("%s description '%s' vs '%s'", full, ours, want);
            const cJSON *vals = cJSON_GetObjectItem(p, "values");
            size_t k = 0;
            cJSON_ArrayForEach(it, vals) {
                if (k >= q->n_values)
                    break;
                if (q->type == C3D_TYPE_CHAR) {
                    rtrim_copy(it->valuestring, want, sizeof want);
                    latin1_to_utf8(q->strings[k], ours, sizeof ours);
                    if (strcmp(want, ours) != 0)
                        mismatch("%s[%zu] '%s' vs '%s'", full, k, ours, want);
                } else if (strcmp(full, "POINT:FRAMES") == 0) {
                    /* ezc3d rewrites POINT:FRAMES to the frame count it read; that count is
                     * compared in check_header. */
                } else if (!close_enough(q->values[k], it->valuedouble, 1e-6, 1e-30)) {
                    mismatch("%s[%zu] %g vs %g", full, k, q->values[k], it->valuedouble);
                }
                k++;
            }
        }
    }
}

static void check_points(const c3d_file *f, const cJSON *data, const cJSON *counts,
                         int first_only)
{
    const c3d_info *in = c3d_get_info(f);
    size_t np = in->n_points;
    const float *xyz = c3d_point_xyz(f), *w4 = c3d_point_fourth(f);
    const uint8_t *fl = c3d_point_flags(f);
    const cJSON *labels = cJSON_GetObjectItem(data, "point_labels");
    size_t i = 0;
    const cJSON *it;
    cJSON_ArrayForEach(it, labels) {
        char want[256];
        rtrim_copy(it->valuestring, want, sizeof want);
        char ours[256];
        latin1_to_utf8(i < np ? c3d_points(f)[i].label : "", ours, sizeof ours);
        if (i < np && strcmp(want, ours) != 0)
            mismatch("point %zu label '%s' vs '%s'", i, ours, want);
        i++;
    }
    const cJSON *frames = cJSON_GetObjectItem(cJSON_GetObjectItem(data, "point_frames"), "frames");
    const cJSON *fr;
    cJSON_ArrayForEach(fr, frames) {
        size_t idx = (size_t)jnum(fr, "index");
        if (first_only && idx > 0)
            continue;
        const cJSON *pts = cJSON_GetObjectItem(fr, "points");
        const cJSON *raw = cJSON_GetObjectItem(fr, "fourth_word_raw");
        for (size_t p = 0; p < np && p < (size_t)cJSON_GetArraySize(pts); p++) {
            size_t s = idx * np + p;
            const cJSON *pt = cJSON_GetArrayItem(pts, (int)p);
            double rw = cJSON_GetArrayItem(raw, (int)p)->valuedouble;
            if (!close_enough(w4[s], rw, 1e-7, 0))
                mismatch("frame %zu point %zu fourth %g vs %g", idx, p, w4[s], rw);
            const cJSON *x = cJSON_GetArrayItem(pt, 0);
            const cJSON *res = cJSON_GetArrayItem(pt, 3);
            int ref_invalid = cJSON_IsNull(x) || (cJSON_IsNumber(res) && res->valuedouble < 0);
            int ours_invalid = !(fl[s] & C3D_SAMPLE_VALID);
            /* residual_caveat: only the sign of ezc3d's residual is comparable. */
            if (ref_invalid != ours_invalid)
                mismatch("frame %zu point %zu valid %d vs ref %d", idx, p, !ours_invalid,
                         !ref_invalid);
            if (!cJSON_IsNull(x))
                for (int a = 0; a < 3; a++) {
                    double r = cJSON_GetArrayItem(pt, a)->valuedouble;
                    if (!close_enough(xyz[3 * s + (size_t)a], r, 2e-6, 1e-4))
                        mismatch("frame %zu point %zu axis %d %.9g vs %.9g", idx, p, a,
                                 xyz[3 * s + (size_t)a], r);
                }
        }
    }
    /* Counts over all frames.  ezc3d sets x, y, z to NaN when its residual is negative, so
     * its "nan" counts missing samples and stored NaNs alike, and its "zero_xyz" counts
     * only samples still finite. */
    if (first_only)
        return;
    const cJSON *neg = cJSON_GetObjectItem(counts, "residual_negative");
    const cJSON *nan = cJSON_GetObjectItem(counts, "nan");
    const cJSON *zero = cJSON_GetObjectItem(counts, "zero_xyz");
    for (size_t p = 0; p < np && p < (size_t)cJSON_GetArraySize(neg); p++) {
        size_t cn = 0, cnan = 0, cz = 0;
        for (size_t k = 0; k < in->n_frames; k++) {
            uint8_t x = fl[k * np + p];
            cn += (x & C3D_SAMPLE_NEG_RESIDUAL) != 0;
            cnan += (x & (C3D_SAMPLE_NEG_RESIDUAL | C3D_SAMPLE_NAN)) != 0;
            cz += (x & C3D_SAMPLE_ZERO_XYZ) && !(x & (C3D_SAMPLE_NEG_RESIDUAL | C3D_SAMPLE_NAN));
        }
        if ((double)cn != cJSON_GetArrayItem(neg, (int)p)->valuedouble)
            mismatch("point %zu negative residuals %zu vs %g", p, cn,
                     cJSON_GetArrayItem(neg, (int)p)->valuedouble);
        if ((double)cnan != cJSON_GetArrayItem(nan, (int)p)->valuedouble)
            mismatch("point %zu nan %zu vs %g", p, cnan, cJSON_GetArrayItem(nan, (int)p)->valuedouble);
        if ((double)cz != cJSON_GetArrayItem(zero, (int)p)->valuedouble)
            mismatch("point %zu zero %zu vs %g", p, cz, cJSON_GetArrayItem(zero, (int)p)->valuedouble);
    }
}

/* ezc3d computes (raw - |OFFSET|) x SCALE x GEN_SCALE; the spec subtracts OFFSET as
 * stored.  The expected value is the reference corrected by (|OFFSET| - OFFSET) x SCALE x
 * GEN_SCALE, with OFFSET, SCALE and GEN_SCALE taken from the reference's own parameter
 * listing (so from outside this reader). */
static double ref_param_value(const cJSON *groups, const char *g, const char *n, size_t i,
                              double dflt)
{
    const cJSON *gr;
    cJSON_ArrayForEach(gr, groups) {
        if (strcmp(jstr(gr, "group"), g) != 0)
            continue;
        const cJSON *p;
        cJSON_ArrayForEach(p, cJSON_GetObjectItem(gr, "parameters")) {
            if (strcmp(jstr(p, "name"), n) != 0)
                continue;
            const cJSON *v = cJSON_GetArrayItem(cJSON_GetObjectItem(p, "values"), (int)i);
            return cJSON_IsNumber(v) ? v->valuedouble : dflt;
        }
    }
    return dflt;
}

static size_t ref_param_count(const cJSON *groups, const char *g, const char *n)
{
    const cJSON *gr;
    cJSON_ArrayForEach(gr, groups) {
        if (strcmp(jstr(gr, "group"), g) != 0)
            continue;
        const cJSON *p;
        cJSON_ArrayForEach(p, cJSON_GetObjectItem(gr, "parameters"))
            if (strcmp(jstr(p, "name"), n) == 0)
                return (size_t)jnum(p, "n_values");
    }
    return SIZE_MAX;
}

static void check_analog(const c3d_file *f, const cJSON *a, const cJSON *groups)
{
    const c3d_info *in = c3d_get_info(f);
    const cJSON *labels = cJSON_GetObjectItem(a, "labels");
    const cJSON *values = cJSON_GetObjectItem(a, "values");
    const c3d_analog_channel *ch = c3d_analog_channels(f);
    const float *sc = c3d_analog_scaled(f);
    size_t na = in->n_analog;
    if ((size_t)cJSON_GetArraySize(labels) != na) {
        mismatch("analog labels %d vs %zu", cJSON_GetArraySize(labels), na);
        return;
    }
    double gen = ref_param_value(groups, "ANALOG", "GEN_SCALE", 0, 1.0);
    /* Where ANALOG:SCALE has fewer entries than channels (evart: 24 of 28), ezc3d reads past
     * its end (values like 1e-312); this reader uses 1, so those channels are skipped. */
    size_t scale_entries = ref_param_count(groups, "ANALOG", "SCALE");
    for (size_t c = 0; c < na; c++) {
        char want[256];
        rtrim_copy(cJSON_GetArrayItem(labels, (int)c)->valuestring, want, sizeof want);
        if (strcmp(want, ch[c].label) != 0)
            mismatch("analog %zu label '%s' vs '%s'", c, ch[c].label, want);
        double off = ref_param_value(groups, "ANALOG", "OFFSET", c, 0.0);
        double scale = ref_param_value(groups, "ANALOG", "SCALE", c, 1.0);
        double corr = (fabs(off) - off) * scale * gen;
        const cJSON *v = cJSON_GetArrayItem(values, (int)c);
        if (c >= scale_entries)
            continue;
        size_t k = 0;
        const cJSON *it;
        cJSON_ArrayForEach(it, v) {
            double want_v = it->valuedouble + corr;
            double ours = sc[k * na + c];
            double tol = 1e-5 * fabs(scale * gen) + 1e-9;
            if (!close_enough(ours, want_v, 2e-6, tol))
                mismatch("analog %zu sample %zu %.9g vs %.9g", c, k, ours, want_v);
            k++;
        }
    }
}

/* Force plates: the struct array against the reference's FORCE_PLATFORM listing. */
static void check_plates(const c3d_file *f, const cJSON *groups)
{
    size_t n;
    const c3d_force_plate *fp = c3d_force_plates(f, &n);
    double used = ref_param_value(groups, "FORCE_PLATFORM", "USED", 0, 0);
    size_t ntypes = ref_param_count(groups, "FORCE_PLATFORM", "TYPE");
    size_t want = used < 1 ? 0 : (size_t)used;
    if (ntypes != SIZE_MAX && want > ntypes)
        want = ntypes;
    if (n != want) {
        mismatch("force plates ours %zu ref %zu", n, want);
        return;
    }
    size_t nch = ref_param_count(groups, "FORCE_PLATFORM", "CHANNEL");
    size_t rows = n && nch != SIZE_MAX ? nch / n : 0;
    for (size_t i = 0; i < n; i++) {
        if (fp[i].type != (int)ref_param_value(groups, "FORCE_PLATFORM", "TYPE", i, -1))
            mismatch("plate %zu type", i);
        for (size_t c = 0; c < fp[i].n_channels && rows; c++)
            if (fp[i].channel[c]
                != (int)ref_param_value(groups, "FORCE_PLATFORM", "CHANNEL", i * rows + c, -1))
                mismatch("plate %zu channel %zu", i, c);
        for (size_t k = 0; k < 12; k++) {
            double r = ref_param_value(groups, "FORCE_PLATFORM", "CORNERS", i * 12 + k, NAN);
            if (!isnan(r) && !close_enough(fp[i].corners[k / 3][k % 3], r, 1e-6, 1e-9))
                mismatch("plate %zu corner value %zu", i, k);
        }
        for (size_t k = 0; k < 3; k++) {
            double r = ref_param_value(groups, "FORCE_PLATFORM", "ORIGIN", i * 3 + k, NAN);
            if (!isnan(r) && !close_enough(fp[i].origin[k], r, 1e-6, 1e-9))
                mismatch("plate %zu origin %zu", i, k);
        }
        if (fp[i].has_cal_matrix) {
            size_t rr = fp[i].cal_rows, cc = fp[i].cal_cols;
            for (size_t a = 0; a < rr; a++)
                for (size_t b = 0; b < cc; b++) {
                    double r = ref_param_value(groups, "FORCE_PLATFORM", "CAL_MATRIX",
                                               i * rr * cc + b * rr + a, NAN);
                    if (!close_enough(fp[i].cal_matrix[a * cc + b], r, 1e-6, 1e-9))
                        mismatch("plate %zu cal (%zu,%zu)", i, a, b);
                }
        }
    }
}

/* Files ezc3d could not read: what this reader does with each, and why. */
static const struct {
    const char *file;
    int expect; /* 0 = read, else the error code */
    const char *why;
} failed_files[] = {
    {"btkdata/Empty.c3d", C3D_E_TRUNCATED, "zero bytes: no header block"},
    {"c3dio/Eb015si.c3d", 0, "MIPS: decoded and compared with Eb015pi's reference"},
    {"c3dio/Eb015sr.c3d", 0, "MIPS: decoded and compared with Eb015pr's reference"},
    {"c3dio/MACsample.c3d", 0, "MIPS integer file with non-standard names: readable"},
    {"c3dio/golfswing.c3d", 0, "ANALOG:OFFSET stored as FLOAT is accepted (any numeric type)"},
    {"c3dio/bad_parameter_section.c3d", 0, "the record chain is intact up to its end record"},
    {"c3dio/Facial-Sing.c3d", 0, "records without the description byte: the chain still links"},
    {"btkdata/mocap36.c3d", 0, "as Facial-Sing"},
};

static void check_file(const char *path, const char *rel, size_t *n_read, size_t *n_failed_ok)
{
    char refpath[4096];
    snprintf(refpath, sizeof refpath, "%s.ref.json", path);
    /* MIPS twins of the c3d.org sample: the Intel file's reference. */
    if (strstr(rel, "Eb015si.c3d") || strstr(rel, "Eb015sr.c3d")) {
        snprintf(refpath, sizeof refpath, "%s", path);
        char *s = strstr(refpath, "Eb015s");
        s[5] = 'p';
        strcat(refpath, ".ref.json");
    }
    char *txt = slurp(refpath, NULL);
    assert_non_null(txt);
    cJSON *ref = cJSON_Parse(txt);
    free(txt);
    assert_non_null(ref);
    snprintf(g_file, sizeof g_file, "%s", rel);
    g_fail = 0;

    c3d_file *f = NULL;
    c3d_error err;
    int rc = c3d_open_path(path, NULL, &f, &err);
    const cJSON *mode = cJSON_GetObjectItem(cJSON_GetObjectItem(ref, "ezc3d_read"), "mode");
    int ref_failed = cJSON_IsString(mode) && strcmp(mode->valuestring, "failed") == 0;
    int known = -1;
    for (size_t i = 0; i < sizeof failed_files / sizeof failed_files[0]; i++)
        if (strcmp(failed_files[i].file, rel) == 0)
            known = (int)i;
    if (known >= 0 && failed_files[known].expect) {
        if (rc != failed_files[known].expect)
            mismatch("expected error %d, got %d (%s)", failed_files[known].expect, rc,
                     rc ? err.message : "read");
        else
            (*n_failed_ok)++;
        c3d_close(f);
        cJSON_Delete(ref);
        return;
    }
    if (rc) {
        mismatch("open failed: %d offset %llu: %s", rc, (unsigned long long)err.offset,
                 err.message);
        cJSON_Delete(ref);
        return;
    }
    (*n_read)++;
    {
        /* The JSON dump of every readable file parses and agrees on the counts. */
        char *out = NULL;
        size_t outn = 0;
        FILE *m = open_memstream(&out, &outn);
        assert_non_null(m);
        assert_int_equal(c3d_dump_json(m, f, NULL), 0);
        fclose(m);
        cJSON *d = cJSON_Parse(out);
        if (!d)
            mismatch("dump JSON does not parse");
        else if (jnum(cJSON_GetObjectItem(d, "header"), "n_frames")
                     != (double)c3d_get_info(f)->n_frames
                 || jnum(cJSON_GetObjectItem(d, "data"), "n_points")
                     != (double)c3d_get_info(f)->n_points)
            mismatch("dump JSON counts");
        cJSON_Delete(d);
        free(out);
    }
    check_raw_header(f, cJSON_GetObjectItem(ref, "raw_header_by_dumper"),
                     strstr(rel, "Eb015s") != NULL);
    if (ref_failed && known < 0)
        mismatch("ezc3d failed on this file and no decision is listed in failed_files");
    if (ref_failed && !cJSON_GetObjectItem(ref, "header")) {
        check_raw_names(f, cJSON_GetObjectItem(ref, "raw_parameter_names_by_dumper"));
        /* The frames of the raw header range, all present in these files (MANIFEST.md). */
        const c3d_header *h = c3d_get_header(f);
        const c3d_info *in = c3d_get_info(f);
        if (h->last_frame < h->first_frame
            || in->n_frames != (size_t)(h->last_frame - h->first_frame + 1))
            mismatch("frames %zu, raw header range %u..%u", in->n_frames, h->first_frame,
                     h->last_frame);
        if (in->n_points != h->n_points)
            mismatch("points %zu, raw header %u", in->n_points, h->n_points);
    } else {
        const cJSON *groups = cJSON_GetObjectItem(ref, "parameters");
        double uniq = jnum(ref, "raw_unique_parameter_count_by_dumper");
        /* Duplicated records (bigparlove, PiG calibration) are all kept, in file order. */
        size_t distinct = 0;
        for (size_t i = 0; i < c3d_param_count(f); i++) {
            const c3d_param *p = c3d_param_at(f, i);
            distinct += c3d_param_find(f, p->group, p->name) == p;
        }
        /* At least the dumper's distinct records; more where records run past the declared
         * parameter blocks but stop before the data (FP1, golfswing1, parameterOverflow). */
        if ((double)distinct < uniq)
            mismatch("distinct parameters %zu vs %g", distinct, uniq);
        check_header(f, cJSON_GetObjectItem(ref, "header"), rel);
        check_params(f, groups, cJSON_GetObjectItem(ref, "parameters_not_in_raw_walk"), rel);
        if (!deviates(rel, "frames") && !deviates(rel, "points"))
            check_points(f, cJSON_GetObjectItem(ref, "data"),
                         cJSON_GetObjectItem(ref, "point_invalid_counts"),
                         deviates(rel, "frames_after_0"));
        if (!deviates(rel, "analog"))
            check_analog(f, cJSON_GetObjectItem(ref, "analog_first10"), groups);
        if (!deviates(rel, "params"))
            check_plates(f, groups);
    }
    c3d_close(f);
    cJSON_Delete(ref);
    if (g_fail)
        fprintf(stderr, "%s: %d mismatches\n", rel, g_fail);
}

static void test_corpus(void **state)
{
    (void)state;
    char dir[4096];
    TU_REQUIRE_SHARED(dir, "data/c3d");
    strlist files = {0};
    find_c3d(dir, &files);
    qsort(files.v, files.n, sizeof *files.v, cmp_str);
    assert_true(files.n >= 81);
    size_t n_read = 0, n_err = 0;
    int bad = 0;
    for (size_t i = 0; i < files.n; i++) {
        const char *rel = files.v[i] + strlen(dir) + 1;
        /* cmocka's assertion ends the test; count per file instead so all are reported. */
        snprintf(g_file, sizeof g_file, "%s", rel);
        g_fail = 0;
        char refpath[4096];
        snprintf(refpath, sizeof refpath, "%s.ref.json", files.v[i]);
        struct stat st;
        assert_int_equal(stat(refpath, &st), 0);
        check_file(files.v[i], rel, &n_read, &n_err);
        bad += g_fail != 0;
    }
    fprintf(stderr, "corpus: %zu files, %zu read and compared, %zu expected errors\n", files.n,
            n_read, n_err);
    assert_int_equal(bad, 0);
    assert_int_equal(n_read + n_err, files.n);
    list_free(&files);
}


/* ---- synthetic files ---------------------------------------------------------------------- */

enum { G_POINT = 1, G_ANALOG = 2, G_EVENT = 3, G_FP = 4, G_TRIAL = 5 };

/* A trial of 3 points x 4 frames with 2 analog channels x 3 samples per frame, with values
 * of some entropy, in the given processor type and storage.  Stored values are written to
 * *xyz_out etc. so that tests can compare. */
typedef struct synth {
    float xyz[4 * 3 * 3], fourth[4 * 3], analog[4 * 3 * 2];
    uint8_t *buf;
    size_t size;
} synth;

static void synth_build(synth *y, c3d_processor proc, int is_float, int unsigned_analog)
{
    const float scale = is_float ? -0.0625f : 0.0625f;
    for (size_t fr = 0; fr < 4; fr++)
        for (size_t p = 0; p < 3; p++) {
            size_t s = fr * 3 + p;
            for (size_t a = 0; a < 3; a++) {
                float v = (float)(int)(100.0 * sin(0.7 * (double)(s * 3 + a) + 0.3) * 37.0);
                y->xyz[3 * s + a] = is_float ? v * 0.0625f : v;
            }
            y->fourth[s] = (float)((p + 1) << 8 | (unsigned)(17 + 5 * fr));
        }
    y->fourth[1 * 3 + 2] = -1; /* frame 1, point 2 missing */
    for (size_t k = 0; k < 4 * 3 * 2; k++)
        y->analog[k] = unsigned_analog ? (float)(40000 + 97 * (int)k)
                                       : (float)(-1200 + 211 * (int)k);
    c3dt t;
    c3dt_init(&t, proc);
    c3dt_group(&t, G_POINT, "POINT", "3-D point parameters", 0);
    c3dt_scalar(&t, G_POINT, "USED", 2, 3);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, scale);
    c3dt_scalar(&t, G_POINT, "RATE", 4, 120);
    c3dt_scalar(&t, G_POINT, "FRAMES", 2, 4);
    const char *labels[] = {"Ann:LASI", "RKNE", "LKneeAngles"};
    c3dt_str(&t, G_POINT, "LABELS", 12, 3, labels);
    const char *ang[] = {"LKneeAngles"};
    c3dt_str(&t, G_POINT, "ANGLES", 12, 1, ang);
    const char *units[] = {"mm"};
    c3dt_str(&t, G_POINT, "UNITS", 2, 1, units);
    c3dt_group(&t, G_ANALOG, "ANALOG", "Analog data", 0);
    c3dt_scalar(&t, G_ANALOG, "USED", 2, 2);
    c3dt_scalar(&t, G_ANALOG, "RATE", 4, 360);
    c3dt_scalar(&t, G_ANALOG, "GEN_SCALE", 4, 0.5);
    size_t two = 2;
    double sc[2] = {0.25, -1.5};
    c3dt_num(&t, G_ANALOG, "SCALE", 4, 1, &two, sc, 0, "");
    double off[2] = {unsigned_analog ? -25536 : 7, unsigned_analog ? 2048 : -3};
    c3dt_num(&t, G_ANALOG, "OFFSET", 2, 1, &two, off, 0, "");
    const char *al[] = {"EMG1", "Fz1"};
    c3dt_str(&t, G_ANALOG, "LABELS", 4, 2, al);
    if (unsigned_analog) {
        const char *fmt[] = {"UNSIGNED"};
        c3dt_str(&t, G_ANALOG, "FORMAT", 8, 1, fmt);
    }
    c3dt_spec sp = {.is_float = is_float, .scale = scale, .np = 3, .na = 2, .ns = 3,
                    .nframes = 4, .first_frame = 1, .last_frame = 4, .rate = 120,
                    .xyz = y->xyz, .fourth = y->fourth, .analog = y->analog};
    y->buf = c3dt_finish(&t, &sp, &y->size);
    c3dt_free(&t);
}

static void check_synth(c3d_processor proc, int is_float, int unsigned_analog)
{
    synth y;
    synth_build(&y, proc, is_float, unsigned_analog);
    c3d_file *f = NULL;
    c3d_error err;
    int rc = c3d_open_mem(y.buf, y.size, NULL, &f, &err);
    if (rc)
        fprintf(stderr, "synthetic %d/%d: %s\n", proc, is_float, err.message);
    assert_int_equal(rc, 0);
    const c3d_info *in = c3d_get_info(f);
    assert_int_equal(in->processor, proc);
    assert_int_equal(in->is_float, is_float);
    assert_int_equal(in->n_points, 3);
    assert_int_equal(in->n_frames, 4);
    assert_int_equal(in->n_analog, 2);
    assert_int_equal(in->analog_samples, 3);
    assert_true(fabs(in->point_rate - 120) < 1e-9);
    assert_true(fabs(in->analog_rate - 360) < 1e-9);
    const float *xyz = c3d_point_xyz(f), *res = c3d_point_residual(f);
    const uint8_t *cam = c3d_point_cameras(f), *fl = c3d_point_flags(f);
    for (size_t s = 0; s < 12; s++) {
        for (size_t a = 0; a < 3; a++) {
            double want = is_float ? y.xyz[3 * s + a] : y.xyz[3 * s + a] * 0.0625;
            assert_true(fabs(xyz[3 * s + a] - want) < 1e-9);
        }
        if (s == 1 * 3 + 2) {
            assert_true(res[s] == -1.0f);
            assert_int_equal(cam[s], 0);
            assert_int_equal(fl[s] & C3D_SAMPLE_VALID, 0);
            assert_true(fl[s] & C3D_SAMPLE_NEG_RESIDUAL);
        } else {
            size_t fr = s / 3, p = s % 3;
            /* residual = low byte x |scale|, cameras = high byte (spec). */
            assert_true(fabs(res[s] - (17.0 + 5.0 * (double)fr) * 0.0625) < 1e-9);
            assert_int_equal(cam[s], p + 1);
            assert_true(fl[s] & C3D_SAMPLE_VALID);
        }
    }
    const float *raw = c3d_analog_raw(f), *scd = c3d_analog_scaled(f);
    assert_int_equal(c3d_analog_sample_count(f), 12);
    double sc[2] = {0.25, -1.5};
    double off[2] = {unsigned_analog ? 40000 : 7, unsigned_analog ? 2048 : -3};
    for (size_t k = 0; k < 12; k++)
        for (size_t c = 0; c < 2; c++) {
            double r = y.analog[k * 2 + c];
            if (!is_float && !unsigned_analog && r > 32767)
                r -= 65536;
            assert_true(fabs(raw[k * 2 + c] - r) < 1e-6);
            double want = (r - off[c]) * sc[c] * 0.5;
            assert_true(fabs(scd[k * 2 + c] - want) < 1e-3);
        }
    const c3d_point *pt = c3d_points(f);
    assert_string_equal(pt[0].label, "Ann:LASI");
    assert_string_equal(pt[0].subject, "Ann");
    assert_string_equal(pt[0].name, "LASI");
    assert_string_equal(pt[1].subject, "");
    assert_string_equal(pt[1].name, "RKNE");
    assert_int_equal(pt[0].kind, C3D_POINT_MARKER);
    assert_int_equal(pt[2].kind, C3D_POINT_ANGLE);
    size_t idx = 9;
    assert_int_equal(c3d_point_index(f, "LASI", &idx), 0);
    assert_int_equal(idx, 0);
    assert_int_equal(c3d_point_index(f, "RKNE  ", &idx), 0);
    assert_int_equal(idx, 1);
    assert_int_equal(c3d_point_index(f, "nothing", &idx), C3D_E_NOT_FOUND);
    assert_string_equal(c3d_analog_channels(f)[1].label, "Fz1");
    assert_true(fabs(in->units_to_metres - 0.001) < 1e-15);
    c3d_close(f);
    free(y.buf);
}

static void test_synthetic_formats(void **state)
{
    (void)state;
    const c3d_processor procs[] = {C3D_PROC_INTEL, C3D_PROC_DEC, C3D_PROC_MIPS};
    for (size_t i = 0; i < 3; i++) {
        check_synth(procs[i], 0, 0);
        check_synth(procs[i], 0, 1);
        check_synth(procs[i], 1, 0);
    }
}

/* Float 4th words: -1.0 and NaN are missing, values above 16 bits count as 0xFFFF, a NaN
 * coordinate makes the sample invalid, all-zero coordinates are flagged. */
static void test_float_fourth_word(void **state)
{
    (void)state;
    float xyz[5 * 3] = {1.5f, 2.5f, 3.5f, 0, 0, 0, 4.25f, (float)NAN, 1, 7, 8, 9, 0, 0, 0};
    float fourth[5] = {-1.0f, 0.0f, 2.0f * 256 + 3, 1.7e38f, -16512.0f};
    c3dt t;
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, G_POINT, "POINT", "", 0);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, -0.5);
    c3dt_spec sp = {.is_float = 1, .scale = -0.5f, .np = 5, .nframes = 1, .first_frame = 1,
                    .last_frame = 1, .rate = 100, .xyz = xyz, .fourth = fourth};
    size_t n;
    uint8_t *b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    const uint8_t *fl = c3d_point_flags(f);
    const float *res = c3d_point_residual(f);
    const uint8_t *cam = c3d_point_cameras(f);
    assert_int_equal(fl[0], C3D_SAMPLE_NEG_RESIDUAL);
    assert_int_equal(fl[1], C3D_SAMPLE_VALID | C3D_SAMPLE_ZERO_XYZ);
    assert_int_equal(fl[2], C3D_SAMPLE_NAN);
    assert_true(fabs(res[2] - 1.5) < 1e-9);
    assert_int_equal(cam[2], 2);
    assert_int_equal(fl[3], C3D_SAMPLE_VALID);
    assert_true(fabs(res[3] - 255 * 0.5) < 1e-9);
    assert_int_equal(cam[3], 255);
    assert_int_equal(fl[4], C3D_SAMPLE_NEG_RESIDUAL | C3D_SAMPLE_ZERO_XYZ);
    assert_true(res[4] == -1.0f);
    assert_true(c3d_point_xyz(f)[0] == 1.5f); /* stored coordinates kept when missing */
    c3d_close(f);
    free(b);
}

/* VAX F-floats across their range, down to the values that are denormal in IEEE. */
static void test_dec_float_range(void **state)
{
    (void)state;
    float xyz[6] = {ldexpf(1.0f, -128), -ldexpf(1.375f, -127), 8.0e37f, -1.234567e-20f, 0.0f,
                    2.385f};
    float fourth[2] = {5.0f, 0.0f};
    c3dt t;
    c3dt_init(&t, C3D_PROC_DEC);
    c3dt_group(&t, G_POINT, "POINT", "", 0);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, -0.01);
    c3dt_spec sp = {.is_float = 1, .scale = -0.01f, .np = 2, .nframes = 1, .first_frame = 1,
                    .last_frame = 1, .rate = 100, .xyz = xyz, .fourth = fourth};
    size_t n;
    uint8_t *b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_true(c3d_get_info(f)->point_scale == (double)-0.01f);
    for (size_t k = 0; k < 6; k++)
        assert_true(c3d_point_xyz(f)[k] == xyz[k]);
    assert_true(c3d_point_residual(f)[0] == 5.0f * 0.01f);
    c3d_close(f);
    free(b);
}

/* More than 255 points (LABELS2, DESCRIPTIONS2) and more than 65,535 frames (header last
 * frame 0xFFFF, TRIAL:ACTUAL_*_FIELD, POINT:FRAMES as FLOAT). */
static void test_large_counts(void **state)
{
    (void)state;
    const size_t np = 300, nf_small = 2;
    float *xyz = calloc(np * nf_small * 3, sizeof *xyz), *fourth = calloc(np * nf_small, sizeof *fourth);
    assert_non_null(xyz);
    assert_non_null(fourth);
    for (size_t i = 0; i < np * nf_small * 3; i++)
        xyz[i] = (float)((int)(i * 7919 % 20011) - 10000);
    char names[300][8];
    const char *lab[300];
    for (size_t i = 0; i < np; i++) {
        snprintf(names[i], sizeof names[i], "M%03zu", i);
        lab[i] = names[i];
    }
    c3dt t;
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, G_POINT, "POINT", "", 0);
    c3dt_scalar(&t, G_POINT, "USED", 2, (double)np);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, 0.1);
    c3dt_str(&t, G_POINT, "LABELS", 4, 255, lab);
    c3dt_str(&t, G_POINT, "LABELS2", 4, np - 255, lab + 255);
    c3dt_str(&t, G_POINT, "DESCRIPTIONS", 4, 255, lab);
    c3dt_str(&t, G_POINT, "DESCRIPTIONS2", 4, np - 255, lab + 255);
    c3dt_spec sp = {.is_float = 0, .scale = 0.1f, .np = np, .nframes = nf_small,
                    .first_frame = 1, .last_frame = 2, .rate = 100, .xyz = xyz, .fourth = fourth};
    size_t n;
    uint8_t *b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_int_equal(c3d_get_info(f)->n_points, np);
    assert_string_equal(c3d_points(f)[254].label, "M254");
    assert_string_equal(c3d_points(f)[255].label, "M255");
    assert_string_equal(c3d_points(f)[299].label, "M299");
    assert_string_equal(c3d_points(f)[299].description, "M299");
    assert_string_equal(c3d_points(f)[10].description, "M010");
    assert_true(fabs(c3d_point_xyz(f)[3 * (np + 299) + 2] - xyz[3 * (np + 299) + 2] * 0.1) < 1e-3);
    c3d_close(f);
    free(b);
    free(xyz);
    free(fourth);

    /* 70,000 frames of one point. */
    const size_t nf = 70000;
    xyz = calloc(nf * 3, sizeof *xyz);
    fourth = calloc(nf, sizeof *fourth);
    assert_non_null(xyz);
    for (size_t i = 0; i < nf; i++)
        xyz[3 * i] = (float)(int)(i % 30000);
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, G_POINT, "POINT", "", 0);
    c3dt_scalar(&t, G_POINT, "USED", 2, 1);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, 1.0);
    c3dt_scalar(&t, G_POINT, "FRAMES", 4, (double)nf);
    const char *one[] = {"BALL"};
    c3dt_str(&t, G_POINT, "LABELS", 4, 1, one);
    c3dt_group(&t, G_TRIAL, "TRIAL", "", 0);
    size_t two = 2;
    double st[2] = {1, 0}, en[2] = {(double)(int16_t)(nf & 0xffff), (double)(nf >> 16)};
    c3dt_num(&t, G_TRIAL, "ACTUAL_START_FIELD", 2, 1, &two, st, 0, "");
    c3dt_num(&t, G_TRIAL, "ACTUAL_END_FIELD", 2, 1, &two, en, 0, "");
    c3dt_spec sp2 = {.is_float = 0, .scale = 1.0f, .np = 1, .nframes = nf, .first_frame = 1,
                     .last_frame = 0xFFFF, .rate = 1000, .xyz = xyz, .fourth = fourth};
    b = c3dt_finish(&t, &sp2, &n);
    c3dt_free(&t);
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_int_equal(c3d_get_info(f)->n_frames, nf);
    assert_int_equal(c3d_get_info(f)->first_frame, 1);
    assert_true(c3d_point_xyz(f)[3 * (nf - 1)] == (float)((nf - 1) % 30000));
    size_t dropped;
    if (c3d_warning_count(f, &dropped))
        fprintf(stderr, "unexpected warning: %s\n", c3d_warning_at(f, 0)->message);
    assert_int_equal(c3d_warning_count(f, &dropped), 0);
    c3d_close(f);
    free(b);
    free(xyz);
    free(fourth);
}

/* Header and EVENT-group events, force plates, locked flags, lookups. */
static void test_events_plates_params(void **state)
{
    (void)state;
    float xyz[3] = {1, 2, 3}, fourth[1] = {0};
    float analog[6] = {0};
    c3dt t;
    c3dt_init(&t, C3D_PROC_DEC);
    c3dt_group(&t, G_POINT, "POINT", "3-D", 1);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, -1);
    c3dt_num(&t, G_POINT, "USED", 2, 0, NULL, (double[]){1}, 1, "locked count");
    c3dt_group(&t, G_EVENT, "EVENT", "", 0);
    c3dt_scalar(&t, G_EVENT, "USED", 2, 2);
    const char *el[] = {"Foot Strike", "Ball Release"}, *ec[] = {"Left", "Right"};
    c3dt_str(&t, G_EVENT, "LABELS", 16, 2, el);
    c3dt_str(&t, G_EVENT, "CONTEXTS", 8, 2, ec);
    size_t td[2] = {2, 2};
    double tv[4] = {0, 1.385, 1, 2.25};
    c3dt_num(&t, G_EVENT, "TIMES", 4, 2, td, tv, 0, "");
    c3dt_group(&t, G_ANALOG, "ANALOG", "", 0);
    c3dt_scalar(&t, G_ANALOG, "USED", 2, 6);
    c3dt_group(&t, G_FP, "FORCE_PLATFORM", "", 0);
    c3dt_scalar(&t, G_FP, "USED", 2, 1);
    c3dt_num(&t, G_FP, "TYPE", 2, 1, (size_t[]){1}, (double[]){4}, 0, "");
    double ch[6] = {1, 2, 3, 4, 5, 6};
    c3dt_num(&t, G_FP, "CHANNEL", 2, 2, (size_t[]){6, 1}, ch, 0, "");
    double co[12] = {0, 0, 0, 600, 0, 0, 600, 400, 0, 0, 400, 0};
    c3dt_num(&t, G_FP, "CORNERS", 4, 3, (size_t[]){3, 4, 1}, co, 0, "");
    double orr[3] = {1.25, -2.5, -40.75};
    c3dt_num(&t, G_FP, "ORIGIN", 4, 2, (size_t[]){3, 1}, orr, 0, "");
    double cal[36];
    for (size_t k = 0; k < 36; k++)
        cal[k] = 0.5 + (double)k; /* column-major: element (r, c) = cal[r + 6c] */
    c3dt_num(&t, G_FP, "CAL_MATRIX", 4, 3, (size_t[]){6, 6, 1}, cal, 0, "");
    const float et[2] = {0.5f, 1.75f};
    const char *hl[2] = {"RHS", "LTO"};
    const uint8_t hd[2] = {1, 0};
    c3dt_spec sp = {.is_float = 1, .scale = -1, .np = 1, .na = 6, .ns = 1, .nframes = 1,
                    .first_frame = 1, .last_frame = 1, .rate = 50, .xyz = xyz,
                    .fourth = fourth, .analog = analog, .n_events = 2, .ev_times = et,
                    .ev_labels = hl, .ev_display = hd, .extra_param_blocks = 2};
    size_t n;
    uint8_t *b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    size_t ne;
    const c3d_event *e = c3d_events(f, &ne);
    assert_int_equal(ne, 4);
    assert_int_equal(e[0].source, C3D_EVENT_HEADER);
    assert_string_equal(e[0].label, "RHS");
    assert_true(fabs(e[0].time - 0.5) < 1e-7);
    assert_int_equal(e[0].display, 1);
    assert_int_equal(e[1].display, 0);
    assert_int_equal(e[2].source, C3D_EVENT_GROUP);
    assert_string_equal(e[2].label, "Foot Strike");
    assert_string_equal(e[2].context, "Left");
    assert_true(fabs(e[2].time - 1.385) < 1e-6);
    assert_true(fabs(e[3].time - 62.25) < 1e-6);
    size_t nfp;
    const c3d_force_plate *fp = c3d_force_plates(f, &nfp);
    assert_int_equal(nfp, 1);
    assert_int_equal(fp->type, 4);
    assert_int_equal(fp->n_channels, 6);
    assert_int_equal(fp->channel[5], 6);
    assert_true(fp->corners[2][1] == 400);
    assert_true(fp->origin[2] == -40.75);
    assert_int_equal(fp->has_cal_matrix, 1);
    assert_int_equal(fp->cal_rows, 6);
    assert_true(fp->cal_matrix[1 * 6 + 4] == cal[1 + 6 * 4]);
    const c3d_group *g = c3d_group_at(f, 0);
    assert_string_equal(g->name, "POINT");
    assert_string_equal(g->description, "3-D");
    assert_int_equal(g->locked, 1);
    assert_null(c3d_group_at(f, 99));
    const c3d_param *p = c3d_param_find(f, "point", "used");
    assert_non_null(p);
    assert_int_equal(p->locked, 1);
    assert_string_equal(p->description, "locked count");
    assert_int_equal(p->n_dims, 0);
    assert_int_equal(p->n_values, 1);
    assert_null(c3d_param_at(f, 999));
    double v;
    const char *sv;
    assert_int_equal(c3d_param_number(f, "EVENT", "TIMES", 3, &v), 0);
    assert_true(fabs(v - 2.25) < 1e-6);
    assert_int_equal(c3d_param_number(f, "EVENT", "TIMES", 4, &v), C3D_E_NOT_FOUND);
    assert_int_equal(c3d_param_number(f, "EVENT", "LABELS", 0, &v), C3D_E_TYPE);
    assert_int_equal(c3d_param_number(f, "EVENT", "NOPE", 0, &v), C3D_E_NOT_FOUND);
    assert_int_equal(c3d_param_string(f, "EVENT", "CONTEXTS", 1, &sv), 0);
    assert_string_equal(sv, "Right");
    assert_int_equal(c3d_param_string(f, "EVENT", "CONTEXTS", 2, &sv), C3D_E_NOT_FOUND);
    assert_int_equal(c3d_param_string(f, "EVENT", "TIMES", 0, &sv), C3D_E_TYPE);
    assert_int_equal(c3d_param_string(f, "X", "Y", 0, &sv), C3D_E_NOT_FOUND);
    c3d_close(f);

    /* Metadata only: parameters, no arrays. */
    c3d_options o = {.flags = C3D_OPEN_METADATA_ONLY};
    assert_int_equal(c3d_open_mem(b, n, &o, &f, &err), 0);
    assert_null(c3d_point_xyz(f));
    assert_null(c3d_analog_raw(f));
    assert_int_equal(c3d_get_info(f)->n_frames, 1);
    c3d_close(f);
    free(b);
}

/* Header and parameters that disagree: the documented rule, a warning, and STRICT. */
static void test_contradictions(void **state)
{
    (void)state;
    float xyz[6] = {1, 2, 3, 4, 5, 6}, fourth[2] = {0, 0};
    c3dt t;
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, G_POINT, "POINT", "", 0);
    c3dt_scalar(&t, G_POINT, "SCALE", 4, -1);
    c3dt_scalar(&t, G_POINT, "RATE", 4, 240);
    c3dt_scalar(&t, G_POINT, "FRAMES", 2, 2);
    c3dt_scalar(&t, G_POINT, "USED", 2, 1);
    c3dt_spec sp = {.is_float = 1, .scale = -1, .np = 1, .nframes = 2, .first_frame = 1,
                    .last_frame = 9, .rate = 60, .xyz = xyz, .fourth = fourth};
    size_t n;
    uint8_t *b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_true(c3d_get_info(f)->point_rate == 240);
    assert_int_equal(c3d_get_info(f)->n_frames, 2);
    size_t dropped, nw = c3d_warning_count(f, &dropped);
    int rate = 0, frames = 0;
    for (size_t i = 0; i < nw; i++) {
        rate |= c3d_warning_at(f, i)->code == C3D_W_RATE;
        frames |= c3d_warning_at(f, i)->code == C3D_W_FRAMES;
        assert_true(strlen(c3d_warning_at(f, i)->message) > 10);
    }
    assert_true(rate && frames);
    assert_null(c3d_warning_at(f, nw));
    c3d_close(f);
    c3d_options o = {.flags = C3D_OPEN_STRICT};
    f = (c3d_file *)1;
    assert_int_equal(c3d_open_mem(b, n, &o, &f, &err), C3D_E_MALFORMED);
    assert_null(f);
    assert_non_null(strstr(err.message, "strict"));
    free(b);
}

static void test_errors(void **state)
{
    (void)state;
    c3d_file *f = NULL;
    c3d_error err;
    assert_int_equal(c3d_open_mem("x", 1, NULL, NULL, &err), C3D_E_ARG);
    assert_int_equal(c3d_open_mem(NULL, 5, NULL, &f, &err), C3D_E_ARG);
    assert_int_equal(c3d_open_path(NULL, NULL, &f, &err), C3D_E_ARG);
    assert_int_equal(c3d_open_path("/nonexistent/dir/x.c3d", NULL, &f, &err), C3D_E_IO);
    assert_int_equal(err.offset, C3D_NO_OFFSET);
    assert_non_null(strstr(err.message, "/nonexistent/dir/x.c3d"));
    assert_int_equal(c3d_open_path("/", NULL, &f, &err), C3D_E_IO);
    assert_int_equal(c3d_open_mem(NULL, 0, NULL, &f, &err), C3D_E_TRUNCATED);
    assert_int_equal(err.offset, 0);
    synth y;
    synth_build(&y, C3D_PROC_INTEL, 0, 0);
    uint8_t *b = malloc(y.size);
    memcpy(b, y.buf, y.size);
    b[1] = 0x51;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_MALFORMED);
    assert_int_equal(err.offset, 1);
    memcpy(b, y.buf, y.size);
    b[0] = 0;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_MALFORMED);
    memcpy(b, y.buf, y.size);
    b[0] = 200;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_TRUNCATED);
    memcpy(b, y.buf, y.size);
    b[512 + 3] = 87;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_UNSUPPORTED);
    assert_int_equal(err.offset, 515);
    b[512 + 3] = 7;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_MALFORMED);
    memcpy(b, y.buf, y.size);
    b[16] = 1; /* data start inside the header */
    b[17] = 0;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_MALFORMED);
    assert_int_equal(err.offset, 16);
    memcpy(b, y.buf, y.size);
    b[16] = 0; /* data start 0: POINT:DATA_START is absent, so nothing says where */
    b[17] = 0;
    assert_int_equal(c3d_open_mem(b, y.size, NULL, &f, &err), C3D_E_MALFORMED);
    /* Cut before the first frame: truncated, with the offset where the bytes end. */
    size_t data_at = (size_t)(b[16] = y.buf[16], b[17] = y.buf[17], (y.buf[16] - 1) * 512);
    assert_int_equal(c3d_open_mem(b, data_at + 10, NULL, &f, &err), C3D_E_TRUNCATED);
    assert_int_equal(err.offset, data_at + 10);
    /* A non-finite scale. */
    memcpy(b, y.buf, y.size);
    c3d_close(f);
    free(b);
    free(y.buf);
    assert_null(c3d_get_info(NULL));
    assert_null(c3d_points(NULL));
    assert_int_equal(c3d_param_count(NULL), 0);
    assert_null(c3d_param_find(NULL, "A", "B"));
    c3d_close(NULL);
}

static void test_strerror_and_names(void **state)
{
    (void)state;
    const char *unknown = c3d_strerror(-1);
    assert_non_null(unknown);
    for (int c = 0; c < C3D_STATUS_COUNT; c++) {
        const char *m = c3d_strerror(c);
        assert_non_null(m);
        assert_string_not_equal(m, unknown);
        for (int k = 0; k < c; k++)
            assert_string_not_equal(m, c3d_strerror(k));
    }
    assert_string_equal(c3d_strerror(C3D_STATUS_COUNT), unknown);
    assert_string_equal(c3d_type_name(C3D_TYPE_CHAR), "CHAR");
    assert_string_equal(c3d_type_name(C3D_TYPE_BYTE), "BYTE");
    assert_string_equal(c3d_type_name(C3D_TYPE_INT), "INT");
    assert_string_equal(c3d_type_name(C3D_TYPE_FLOAT), "FLOAT");
    assert_string_equal(c3d_type_name(3), "unknown");
    assert_string_equal(c3d_point_kind_name(C3D_POINT_MOMENT), "moment");
    assert_string_equal(c3d_point_kind_name((c3d_point_kind)77), "unknown");
    double m;
    assert_int_equal(c3d_units_to_metres(" mm ", &m), 0);
    assert_true(m == 1e-3);
    assert_int_equal(c3d_units_to_metres("M", &m), 0);
    assert_true(m == 1.0);
    assert_int_equal(c3d_units_to_metres("in", &m), 0);
    assert_true(m == 0.0254);
    assert_int_equal(c3d_units_to_metres("furlong", &m), C3D_E_NOT_FOUND);
    assert_true(m == 0);
    assert_int_equal(c3d_units_to_metres("", &m), C3D_E_NOT_FOUND);
    assert_int_equal(c3d_units_to_metres(NULL, &m), C3D_E_NOT_FOUND);
}

/* The MIPS and DEC variants of the c3d.org sample decode to the Intel ones, sample for
 * sample (the six files hold one trial). */
static void test_processor_twins(void **state)
{
    (void)state;
    char dir[4096];
    TU_REQUIRE_SHARED(dir, "data/c3d/c3dio/Eb015pi.c3d");
    const char *pairs[][2] = {{"Eb015pi", "Eb015si"}, {"Eb015pi", "Eb015vi"},
                              {"Eb015pr", "Eb015sr"}, {"Eb015pr", "Eb015vr"}};
    for (size_t i = 0; i < 4; i++) {
        char pa[4200], pb[4200];
        snprintf(pa, sizeof pa, "%s/data/c3d/c3dio/%s.c3d", tu_shared_dir(), pairs[i][0]);
        snprintf(pb, sizeof pb, "%s/data/c3d/c3dio/%s.c3d", tu_shared_dir(), pairs[i][1]);
        c3d_file *a, *b;
        c3d_error err;
        assert_int_equal(c3d_open_path(pa, NULL, &a, &err), 0);
        assert_int_equal(c3d_open_path(pb, NULL, &b, &err), 0);
        const c3d_info *ia = c3d_get_info(a), *ib = c3d_get_info(b);
        assert_int_equal(ia->n_frames, ib->n_frames);
        assert_int_equal(ia->n_points, ib->n_points);
        size_t ns = ia->n_frames * ia->n_points;
        for (size_t s = 0; s < 3 * ns; s++)
            assert_true(fabs(c3d_point_xyz(a)[s] - c3d_point_xyz(b)[s])
                        <= 1e-6 * fabs(c3d_point_xyz(a)[s]) + 1e-6);
        assert_memory_equal(c3d_point_flags(a), c3d_point_flags(b), ns);
        size_t na = c3d_analog_sample_count(a) * ia->n_analog;
        for (size_t k = 0; k < na; k++)
            assert_true(fabs(c3d_analog_scaled(a)[k] - c3d_analog_scaled(b)[k]) < 1e-3);
        c3d_close(a);
        c3d_close(b);
    }
}

/* Group events from shared files: EVENT (Vicon, with contexts) and EVENTS (BKIN). */
static void test_group_events(void **state)
{
    (void)state;
    char path[4096];
    TU_REQUIRE_SHARED(path, "data/c3d/c3dio/BKINtechnologies.c3d");
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_path(path, NULL, &f, &err), 0);
    size_t n;
    const c3d_event *e = c3d_events(f, &n);
    assert_int_equal(n, 2);
    assert_string_equal(e[1].label, "TARGET_ON");
    assert_int_equal(e[1].source, C3D_EVENT_GROUP);
    assert_true(fabs(e[1].time - 1.614) < 1e-6);
    assert_non_null(strstr(e[0].description, "wait at centre"));
    c3d_close(f);
    /* The values are read here from the reference's EVENT listing (USED, LABELS, CONTEXTS,
     * TIMES as minutes/seconds pairs). */
    TU_REQUIRE_SHARED(path, "data/c3d/c3dio/gait-pig-nz.c3d.ref.json");
    char *txt = slurp(path, NULL);
    cJSON *ref = cJSON_Parse(txt);
    free(txt);
    assert_non_null(ref);
    const cJSON *labels = NULL, *contexts = NULL, *times = NULL, *g, *p;
    cJSON_ArrayForEach(g, cJSON_GetObjectItem(ref, "parameters"))
        if (strcmp(jstr(g, "group"), "EVENT") == 0)
            cJSON_ArrayForEach(p, cJSON_GetObjectItem(g, "parameters")) {
                const cJSON *v = cJSON_GetObjectItem(p, "values");
                if (strcmp(jstr(p, "name"), "LABELS") == 0)
                    labels = v;
                else if (strcmp(jstr(p, "name"), "CONTEXTS") == 0)
                    contexts = v;
                else if (strcmp(jstr(p, "name"), "TIMES") == 0)
                    times = v;
            }
    assert_true(labels && contexts && times);
    TU_REQUIRE_SHARED(path, "data/c3d/c3dio/gait-pig-nz.c3d");
    assert_int_equal(c3d_open_path(path, NULL, &f, &err), 0);
    e = c3d_events(f, &n);
    assert_int_equal(n, 7);
    for (size_t i = 0; i < n; i++) {
        char want[64];
        rtrim_copy(cJSON_GetArrayItem(labels, (int)i)->valuestring, want, sizeof want);
        assert_string_equal(e[i].label, want);
        rtrim_copy(cJSON_GetArrayItem(contexts, (int)i)->valuestring, want, sizeof want);
        assert_string_equal(e[i].context, want);
        double t = 60 * cJSON_GetArrayItem(times, (int)(2 * i))->valuedouble
                   + cJSON_GetArrayItem(times, (int)(2 * i + 1))->valuedouble;
        assert_true(fabs(e[i].time - t) < 1e-6);
    }
    c3d_close(f);
    cJSON_Delete(ref);
}

/* The JSON dump parses and follows the reference layout: keys, frame indices, values. */
static void test_dump_json(void **state)
{
    (void)state;
    char dir[4096];
    TU_REQUIRE_SHARED(dir, "data/c3d");
    const char *files[][2] = {{"c3dio/Eb015pi.c3d", "c3dio/Eb015pi.c3d"},
                              {"c3dio/Eb015si.c3d", "c3dio/Eb015pi.c3d"},
                              {"c3dio/Eb015vr.c3d", "c3dio/Eb015vr.c3d"},
                              {"c3dio/gait-pig-nz.c3d", "c3dio/gait-pig-nz.c3d"},
                              {"ezc3d-testfiles/Qualisys.c3d", "ezc3d-testfiles/Qualisys.c3d"}};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[4200], rp[4300];
        snprintf(path, sizeof path, "%s/%s", dir, files[i][0]);
        snprintf(rp, sizeof rp, "%s/%s.ref.json", dir, files[i][1]);
        c3d_file *f;
        c3d_error err;
        assert_int_equal(c3d_open_path(path, NULL, &f, &err), 0);
        char *out = NULL;
        size_t outn = 0;
        FILE *m = open_memstream(&out, &outn);
        assert_non_null(m);
        c3d_dump_options o = {.file = files[i][0], .file_bytes = 12345};
        assert_int_equal(c3d_dump_json(m, f, &o), 0);
        fclose(m);
        cJSON *ours = cJSON_Parse(out);
        assert_non_null(ours);
        char *rt = slurp(rp, NULL);
        cJSON *ref = cJSON_Parse(rt);
        free(rt);
        assert_non_null(ref);
        assert_string_equal(jstr(ours, "file"), files[i][0]);
        assert_true(jnum(ours, "file_bytes") == 12345);
        /* Every key of the reference's compared sections exists in ours. */
        const char *sections[] = {"header", "parameters", "data", "point_invalid_counts",
                                  "analog_first10"};
        for (size_t s = 0; s < 5; s++)
            assert_non_null(cJSON_GetObjectItem(ours, sections[s]));
        const cJSON *rh = cJSON_GetObjectItem(ref, "header"), *oh = cJSON_GetObjectItem(ours, "header");
        const cJSON *it;
        cJSON_ArrayForEach(it, rh) {
            if (strcmp(it->string, "note") == 0)
                continue;
            const cJSON *o2 = cJSON_GetObjectItem(oh, it->string);
            assert_non_null(o2);
            if (cJSON_IsNumber(it) && strcmp(it->string, "processor") != 0)
                assert_true(close_enough(o2->valuedouble, it->valuedouble, 1e-6, 1e-9));
        }
        const cJSON *rf = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(ref, "data"),
                                                                  "point_frames"), "frames");
        const cJSON *of = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(ours, "data"),
                                                                  "point_frames"), "frames");
        assert_int_equal(cJSON_GetArraySize(rf), cJSON_GetArraySize(of));
        for (int k = 0; k < cJSON_GetArraySize(rf); k++) {
            const cJSON *a = cJSON_GetArrayItem(rf, k), *b = cJSON_GetArrayItem(of, k);
            assert_true(jnum(a, "index") == jnum(b, "index"));
            const cJSON *pa = cJSON_GetArrayItem(cJSON_GetObjectItem(a, "points"), 0);
            const cJSON *pb = cJSON_GetArrayItem(cJSON_GetObjectItem(b, "points"), 0);
            if (!cJSON_IsNull(cJSON_GetArrayItem(pa, 0)))
                assert_true(close_enough(cJSON_GetArrayItem(pb, 1)->valuedouble,
                                         cJSON_GetArrayItem(pa, 1)->valuedouble, 1e-6, 1e-4));
            assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(a, "fourth_word_raw")),
                             cJSON_GetArraySize(cJSON_GetObjectItem(b, "fourth_word_raw")));
        }
        /* Analog first values (these files have non-negative offsets: ezc3d's |OFFSET| is
         * the spec's OFFSET). */
        const cJSON *ra = cJSON_GetObjectItem(cJSON_GetObjectItem(ref, "analog_first10"), "values");
        const cJSON *oa = cJSON_GetObjectItem(cJSON_GetObjectItem(ours, "analog_first10"), "values");
        assert_int_equal(cJSON_GetArraySize(ra), cJSON_GetArraySize(oa));
        if (cJSON_GetArraySize(ra) > 0) {
            double a0 = cJSON_GetArrayItem(cJSON_GetArrayItem(ra, 0), 3)->valuedouble;
            double b0 = cJSON_GetArrayItem(cJSON_GetArrayItem(oa, 0), 3)->valuedouble;
            assert_true(close_enough(b0, a0, 1e-5, 1e-6));
        }
        /* Parameters: same groups and names, same truncation at 32 values. */
        const cJSON *g;
        cJSON_ArrayForEach(g, cJSON_GetObjectItem(ref, "parameters")) {
            const cJSON *og = NULL, *x;
            cJSON_ArrayForEach(x, cJSON_GetObjectItem(ours, "parameters"))
                if (strcmp(jstr(x, "group"), jstr(g, "group")) == 0)
                    og = x;
            assert_non_null(og);
            const cJSON *p;
            cJSON_ArrayForEach(p, cJSON_GetObjectItem(g, "parameters")) {
                const cJSON *op = NULL;
                cJSON_ArrayForEach(x, cJSON_GetObjectItem(og, "parameters"))
                    if (strcmp(jstr(x, "name"), jstr(p, "name")) == 0)
                        op = x;
                if (!op)
                    continue; /* ezc3d's invented defaults */
                if (cJSON_IsTrue(cJSON_GetObjectItem(op, "truncated"))
                    != cJSON_IsTrue(cJSON_GetObjectItem(p, "truncated")))
                    fprintf(stderr, "%s %s:%s truncated differs\n", files[i][0], jstr(g, "group"),
                            jstr(p, "name"));
                assert_int_equal(cJSON_IsTrue(cJSON_GetObjectItem(op, "truncated")),
                                 cJSON_IsTrue(cJSON_GetObjectItem(p, "truncated")));
                assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(op, "values")),
                                 cJSON_GetArraySize(cJSON_GetObjectItem(p, "values")));
            }
        }
        cJSON_Delete(ours);
        cJSON_Delete(ref);
        free(out);

        /* The summary names the counts. */
        out = NULL;
        m = open_memstream(&out, &outn);
        assert_int_equal(c3d_dump_summary(m, f), 0);
        fclose(m);
        char want[64];
        snprintf(want, sizeof want, "frames:    %zu ", c3d_get_info(f)->n_frames);
        assert_non_null(strstr(out, want));
        free(out);
        c3d_close(f);
    }
    assert_int_equal(c3d_dump_json(NULL, NULL, NULL), C3D_E_ARG);
    assert_int_equal(c3d_dump_summary(stdout, NULL), C3D_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror_and_names),
        cmocka_unit_test(test_synthetic_formats),
        cmocka_unit_test(test_float_fourth_word),
        cmocka_unit_test(test_dec_float_range),
        cmocka_unit_test(test_large_counts),
        cmocka_unit_test(test_events_plates_params),
        cmocka_unit_test(test_contradictions),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_processor_twins),
        cmocka_unit_test(test_group_events),
        cmocka_unit_test(test_dump_json),
        cmocka_unit_test(test_corpus),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
