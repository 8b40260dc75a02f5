/* test_c3d_malformed.c - the C3D reader on truncated and corrupted input: a clear error, never a crash.
 *
 * Every shared file is cut at each 512-byte block boundary of its header and parameter
 * section and at a sample of offsets in its data; a subset of small files of every
 * processor type and storage gets its record pointers, counts, types, dimensions and the
 * header's words corrupted from a fixed seed; synthetic files carry hand-made extremes; and
 * every input the fuzzer ever crashed on (tests/fuzz/crashes) is replayed.  Each input is
 * copied into a buffer of exactly its size, so AddressSanitizer sees any read past it.  The
 * contract checked: an error with a code and a message, or a read whose arrays can be
 * walked end to end; never a crash, never a leak (LeakSanitizer runs in the sanitizer build).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "c3d.h"
#include "c3d_dump.h"
#include "c3d_testfile.h"
#include "testutil.h"

/* ---- the check applied to every input ------------------------------------------------------- */

static size_t g_ok, g_err;
static volatile double g_sink;

/* Opens size bytes of data (copied into an exact-size buffer) and checks the contract. */
static void probe(const uint8_t *data, size_t size)
{
    uint8_t *b = malloc(size ? size : 1);
    assert_non_null(b);
    if (size)
        memcpy(b, data, size);
    c3d_file *f = (c3d_file *)&g_sink; /* must be reset to NULL on failure */
    c3d_error err;
    memset(&err, 0x5a, sizeof err);
    int rc = c3d_open_mem(b, size, NULL, &f, &err);
    free(b); /* the handle must not keep the buffer */
    if (rc) {
        assert_null(f);
        assert_true(rc > 0 && rc < C3D_STATUS_COUNT);
        assert_int_equal(err.code, rc);
        assert_true(err.message[0] != 0);
        assert_true(memchr(err.message, 0, sizeof err.message) != NULL);
        assert_true(err.offset == C3D_NO_OFFSET || err.offset <= size);
        g_err++;
        return;
    }
    g_ok++;
    const c3d_info *in = c3d_get_info(f);
    assert_true(in->data_bytes <= size);
    size_t ns = in->n_frames * in->n_points;
    const float *xyz = c3d_point_xyz(f), *res = c3d_point_residual(f);
    const uint8_t *fl = c3d_point_flags(f), *cam = c3d_point_cameras(f);
    if (ns)
        assert_true(xyz && res && fl && cam && c3d_point_fourth(f));
    double acc = 0;
    for (size_t i = 0; i < ns; i++) {
        acc += xyz[3 * i] + xyz[3 * i + 1] + xyz[3 * i + 2] + res[i] + fl[i] + cam[i];
        /* valid implies a residual >= 0 */
        if (fl[i] & C3D_SAMPLE_VALID)
            assert_true(res[i] >= 0);
    }
    size_t nan = c3d_analog_sample_count(f) * in->n_analog;
    const float *ar = c3d_analog_raw(f), *as = c3d_analog_scaled(f);
    if (nan)
        assert_true(ar && as);
    for (size_t i = 0; i < nan; i++)
        acc += ar[i] + as[i];
    const c3d_point *pt = c3d_points(f);
    for (size_t i = 0; i < in->n_points; i++)
        acc += (double)(strlen(pt[i].label) + strlen(pt[i].subject) + strlen(pt[i].name)
                        + strlen(pt[i].description));
    const c3d_analog_channel *ch = c3d_analog_channels(f);
    for (size_t i = 0; i < in->n_analog; i++)
        acc += (double)(strlen(ch[i].label) + strlen(ch[i].units)) + ch[i].scale + ch[i].offset;
    for (size_t i = 0; i < c3d_param_count(f); i++) {
        const c3d_param *p = c3d_param_at(f, i);
        acc += (double)(strlen(p->group) + strlen(p->name) + strlen(p->description));
        for (size_t d = 0; d < p->n_dims; d++)
            acc += (double)p->dims[d];
        for (size_t k = 0; k < p->n_values; k++)
            acc += p->type == C3D_TYPE_CHAR ? (double)strlen(p->strings[k]) : p->values[k];
        if (p->raw_size)
            acc += p->raw[p->raw_size - 1];
    }
    size_t n;
    const c3d_event *ev = c3d_events(f, &n);
    for (size_t i = 0; i < n; i++)
        acc += ev[i].time + (double)(strlen(ev[i].label) + strlen(ev[i].context));
    const c3d_force_plate *fp = c3d_force_plates(f, &n);
    for (size_t i = 0; i < n; i++) {
        assert_true(fp[i].n_channels <= C3D_FP_MAX_CHANNELS);
        assert_true(fp[i].cal_rows * fp[i].cal_cols <= C3D_FP_MAX_CHANNELS * C3D_FP_MAX_CHANNELS);
        acc += fp[i].corners[3][2];
    }
    size_t dropped, nw = c3d_warning_count(f, &dropped);
    assert_true(nw <= C3D_MAX_WARNINGS);
    for (size_t i = 0; i < nw; i++)
        assert_true(c3d_warning_at(f, i)->message[0] != 0);
    g_sink = acc;
    c3d_close(f);
}

/* ---- shared files ------------------------------------------------------------------------------ */

typedef struct { char **v; size_t n, cap; } strlist;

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
        size_t len = strlen(e->d_name);
        if (S_ISDIR(st.st_mode))
            find_c3d(p, out);
        else if (len > 4 && (strcmp(e->d_name + len - 4, ".c3d") == 0
                             || strcmp(e->d_name + len - 4, ".C3D") == 0)) {
            if (out->n == out->cap) {
                out->cap = out->cap ? 2 * out->cap : 64;
                out->v = realloc(out->v, out->cap * sizeof *out->v);
                assert_non_null(out->v);
            }
            out->v[out->n++] = strdup(p);
        }
    }
    closedir(d);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static uint8_t *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long sz = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc(sz > 0 ? (size_t)sz : 1);
    if (b && sz > 0 && fread(b, 1, (size_t)sz, f) != (size_t)sz) {
        free(b);
        b = NULL;
    }
    fclose(f);
    *n = sz > 0 ? (size_t)sz : 0;
    return b;
}

static int load_corpus(strlist *files, char *dir, size_t dirn)
{
    if (!tu_shared_path(dir, dirn, "data/c3d"))
        return 0;
    find_c3d(dir, files);
    qsort(files->v, files->n, sizeof *files->v, cmp_str);
    return 1;
}

static void free_corpus(strlist *files)
{
    for (size_t i = 0; i < files->n; i++)
        free(files->v[i]);
    free(files->v);
}

/* Deterministic generator (64-bit LCG, high bits). */
static uint64_t g_rng = 0x2385C3D5EEDull;

static uint32_t rnd(void)
{
    g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(g_rng >> 33);
}

/* The header's data start and parameter block, read here independently of the reader
 * (Intel/DEC byte order unless the processor byte says MIPS). */
static size_t data_start_of(const uint8_t *b, size_t n)
{
    if (n < 512 || b[0] == 0)
        return 0;
    size_t po = ((size_t)b[0] - 1) * 512;
    int be = po + 3 < n && b[po + 3] == 86;
    unsigned ds = be ? (unsigned)b[16] << 8 | b[17] : (unsigned)b[17] << 8 | b[16];
    return ds ? ((size_t)ds - 1) * 512 : 0;
}

static void test_truncations(void **state)
{
    (void)state;
    char dir[4096];
    strlist files = {0};
    if (!load_corpus(&files, dir, sizeof dir)) {
        fprintf(stderr, "SKIP: %s not found\n", dir);
        skip();
    }
    g_ok = g_err = 0;
    size_t probes = 0;
    for (size_t i = 0; i < files.n; i++) {
        size_t n;
        uint8_t *b = slurp(files.v[i], &n);
        assert_non_null(b);
        size_t ds = data_start_of(b, n);
        if (ds > n)
            ds = n;
        /* Every block boundary of header and parameters, and one byte either side. */
        for (size_t cut = 0; cut <= ds; cut += 512) {
            for (int d = -1; d <= 1; d++) {
                if ((d < 0 && cut == 0) || cut + (size_t)(d + 1) > n + 1)
                    continue;
                size_t c = (size_t)((long)cut + d);
                if (c > n)
                    continue;
                probe(b, c);
                probes++;
            }
        }
        /* A sample of offsets in the data: 6 spread ones and 2 random ones. */
        if (n > ds + 1) {
            for (size_t k = 1; k <= 6; k++) {
                probe(b, ds + (n - ds) * k / 7);
                probes++;
            }
            for (size_t k = 0; k < 2; k++) {
                probe(b, ds + 1 + rnd() % (n - ds - 1));
                probes++;
            }
        }
        free(b);
    }
    fprintf(stderr, "truncations: %zu inputs, %zu read, %zu errors\n", probes, g_ok, g_err);
    assert_true(g_err > 0 && g_ok > 0);
    free_corpus(&files);
}

/* Positions of the fields of each parameter record, found by an independent walk. */
typedef struct {
    size_t name_len, group_id, next_off, type, ndims, dims, data; /* byte positions */
    size_t ndim_count, data_size;
    int is_group;
} rec_pos;

static size_t walk_records(const uint8_t *b, size_t n, rec_pos *out, size_t max)
{
    if (n < 512 || b[0] == 0)
        return 0;
    size_t po = ((size_t)b[0] - 1) * 512;
    if (po + 4 > n)
        return 0;
    int be = b[po + 3] == 86;
    size_t end = data_start_of(b, n);
    if (end == 0 || end > n)
        end = n;
    size_t pos = po + 4, k = 0;
    while (k < max && pos + 4 <= end) {
        int nl = (int8_t)b[pos];
        if (nl == 0)
            break;
        size_t len = (size_t)(nl < 0 ? -nl : nl);
        rec_pos r = {.name_len = pos, .group_id = pos + 1, .next_off = pos + 2 + len};
        if (r.next_off + 2 > end)
            break;
        int id = (int8_t)b[pos + 1];
        unsigned off = be ? (unsigned)b[r.next_off] << 8 | b[r.next_off + 1]
                          : (unsigned)b[r.next_off + 1] << 8 | b[r.next_off];
        r.is_group = id < 0;
        if (id > 0 && r.next_off + 4 <= end) {
            r.type = r.next_off + 2;
            r.ndims = r.type + 1;
            r.dims = r.ndims + 1;
            r.ndim_count = b[r.ndims];
            r.data = r.dims + r.ndim_count;
        }
        out[k++] = r;
        if ((int16_t)off <= 0)
            break;
        pos = r.next_off + off;
    }
    return k;
}

/* Corrupts one field chosen at random and probes the result. */
static void corrupt_once(const uint8_t *orig, size_t n, uint8_t *work, const rec_pos *recs,
                         size_t nrec)
{
    memcpy(work, orig, n);
    size_t po = ((size_t)orig[0] - 1) * 512;
    int edits = 1 + (int)(rnd() % 3);
    for (int e = 0; e < edits; e++) {
        uint32_t what = rnd() % 10;
        const rec_pos *r = nrec ? &recs[rnd() % nrec] : NULL;
        uint8_t v8 = (uint8_t)rnd();
        static const uint8_t extremes[] = {0, 1, 0x7f, 0x80, 0xff, 0xfe, 2, 4};
        if (rnd() % 2)
            v8 = extremes[rnd() % sizeof extremes];
        switch (what) {
        case 0: /* next-record offset */
            if (r) {
                work[r->next_off] = v8;
                work[r->next_off + 1] = (uint8_t)(rnd() % 3 == 0 ? 0xff : rnd());
            }
            break;
        case 1: /* name length */
            if (r)
                work[r->name_len] = v8;
            break;
        case 2: /* group id */
            if (r)
                work[r->group_id] = v8;
            break;
        case 3: /* type */
            if (r && r->type)
                work[r->type] = extremes[rnd() % sizeof extremes];
            break;
        case 4: /* number of dimensions */
            if (r && r->ndims)
                work[r->ndims] = v8;
            break;
        case 5: /* a dimension */
            if (r && r->ndims && r->ndim_count)
                work[r->dims + rnd() % r->ndim_count] = v8;
            break;
        case 6: /* a count in the data of a record (e.g. USED, FRAMES, SCALE) */
            if (r && r->data && r->data + 2 <= n) {
                work[r->data] = v8;
                work[r->data + 1] = (uint8_t)rnd();
            }
            break;
        case 7: { /* a header word among 1-12 (counts, frames, scale, data start, rate) */
            size_t w = rnd() % 12;
            work[2 * w] = v8;
            work[2 * w + 1] = (uint8_t)rnd();
            break;
        }
        case 8: /* the parameter block count or processor byte */
            if (po + 4 <= n)
                work[po + 2 + rnd() % 2] = v8;
            break;
        default: /* any byte of the header or parameter section */
            work[rnd() % (po + 512 < n ? po + 512 : n)] = v8;
            break;
        }
    }
    probe(work, n);
}

static void test_corruptions(void **state)
{
    (void)state;
    char dir[4096];
    strlist files = {0};
    if (!load_corpus(&files, dir, sizeof dir)) {
        fprintf(stderr, "SKIP: %s not found\n", dir);
        skip();
    }
    /* Small files of every processor and storage, events and force plates. */
    static const char *const subset[] = {
        "c3dio/Eb015pi.c3d", "c3dio/Eb015vr.c3d", "c3dio/Eb015si.c3d", "c3dio/Eb015sr.c3d",
        "c3dio/TYPE-2.C3D", "c3dio/kyowadengyo.c3d", "c3dio/basketball.c3d",
        "c3dio/admarche2.c3d", "btkdata/MyCube.c3d", "btkdata/Analysis.c3d",
        "btkdata/PiG_Calibration-FlatFoot-One.c3d", "ezc3d-testfiles/Optotrak.c3d",
        "c3dio/golfswing.c3d", "c3dio/MACsample.c3d",
    };
    g_ok = g_err = 0;
    size_t probes = 0;
    for (size_t s = 0; s < sizeof subset / sizeof subset[0]; s++) {
        char path[4300];
        snprintf(path, sizeof path, "%s/%s", dir, subset[s]);
        size_t n;
        uint8_t *b = slurp(path, &n);
        assert_non_null(b);
        rec_pos recs[512];
        size_t nrec = walk_records(b, n, recs, 512);
        assert_true(nrec > 0);
        uint8_t *work = malloc(n);
        assert_non_null(work);
        for (int k = 0; k < 400; k++) {
            corrupt_once(b, n, work, recs, nrec);
            probes++;
        }
        free(work);
        free(b);
    }
    fprintf(stderr, "corruptions: %zu inputs, %zu read, %zu errors\n", probes, g_ok, g_err);
    assert_true(g_err > 0 && g_ok > 0);
    free_corpus(&files);
}

/* Hand-made extremes that random edits rarely reach. */
static void test_synthetic_extremes(void **state)
{
    (void)state;
    float xyz[6] = {1, 2, 3, 4, 5, 6}, fourth[2] = {0, 0};
    g_ok = g_err = 0;

    /* Zero-length strings in huge numbers: bounded by C3D_MAX_EMPTY_STRINGS. */
    c3dt t;
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, 1, "POINT", "", 0);
    c3dt_scalar(&t, 1, "SCALE", 4, -1);
    for (int k = 0; k < 40; k++) {
        char name[16];
        snprintf(name, sizeof name, "E%d", k);
        c3dt_record(&t, 1, name, 0);
        uint8_t h[] = {0xff, 7, 0, 255, 255, 255, 255, 255, 255};
        c3dt_put(&t, h, sizeof h);
        c3dt_desc(&t, "");
    }
    c3dt_spec sp = {.is_float = 1, .scale = -1, .np = 1, .nframes = 2, .first_frame = 1,
                    .last_frame = 2, .rate = 50, .xyz = xyz, .fourth = fourth};
    size_t n;
    uint8_t *b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    c3d_file *f;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    size_t total = 0;
    for (size_t i = 0; i < c3d_param_count(f); i++)
        if (c3d_param_at(f, i)->type == C3D_TYPE_CHAR)
            total += c3d_param_at(f, i)->n_values;
    assert_true(total <= C3D_MAX_EMPTY_STRINGS);
    size_t dropped;
    assert_true(c3d_warning_count(f, &dropped) > 0);
    c3d_close(f);
    probe(b, n);
    free(b);

    /* Counts far beyond the data: POINT:USED 32767, ANALOG:USED 32767 with 1 sample,
     * POINT:FRAMES 30000. */
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, 1, "POINT", "", 0);
    c3dt_scalar(&t, 1, "SCALE", 4, -1);
    c3dt_scalar(&t, 1, "USED", 2, 32767);
    c3dt_scalar(&t, 1, "FRAMES", 2, 30000);
    c3dt_group(&t, 2, "ANALOG", "", 0);
    c3dt_scalar(&t, 2, "USED", 2, 32767);
    c3dt_group(&t, 3, "FORCE_PLATFORM", "", 0);
    c3dt_scalar(&t, 3, "USED", 2, 32767);
    c3dt_group(&t, 4, "EVENT", "", 0);
    c3dt_scalar(&t, 4, "USED", 2, 32767);
    const char *lab[] = {"A"};
    c3dt_str(&t, 4, "LABELS", 1, 1, lab);
    b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), C3D_E_TRUNCATED);
    probe(b, n);
    free(b);

    /* A next-record offset of 0xFFF0 (a backwards -16 if read signed): the walk ends. */
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, 1, "POINT", "", 0);
    c3dt_scalar(&t, 1, "SCALE", 4, -1);
    size_t loop_at = t.last_off;
    b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    b[512 + 4 + loop_at] = 0xF0; /* -16: backwards */
    b[512 + 4 + loop_at + 1] = 0xFF;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_true(c3d_warning_count(f, &dropped) > 0);
    c3d_close(f);
    probe(b, n);
    /* Every header word set to its extreme values in turn. */
    uint8_t *w = malloc(n);
    assert_non_null(w);
    for (size_t word = 0; word < 12; word++)
        for (int v = 0; v < 4; v++) {
            memcpy(w, b, n);
            static const uint16_t vals[] = {0, 1, 0x7fff, 0xffff};
            w[2 * word] = (uint8_t)vals[v];
            w[2 * word + 1] = (uint8_t)(vals[v] >> 8);
            probe(w, n);
        }
    free(w);
    free(b);

    /* More records than C3D_MAX_RECORDS (the header's data start lets the section run past
     * its 255-block byte): the walk stops with a warning, and lookups and the dump stay
     * fast (indexed, not quadratic). */
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, 1, "POINT", "", 0);
    c3dt_scalar(&t, 1, "SCALE", 4, -1);
    for (unsigned k = 0; k < C3D_MAX_RECORDS + 100; k++) {
        char name[16];
        snprintf(name, sizeof name, "P%05u", k % 50000);
        c3dt_scalar(&t, 1 + (int)(k % 3), name, 1, (double)(k % 100));
    }
    b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_int_equal(c3d_param_count(f), C3D_MAX_RECORDS - 1); /* plus the group record */
    assert_true(c3d_warning_count(f, &dropped) > 0);
    assert_non_null(c3d_param_find(f, "point", "p00007"));
    FILE *devnull = fopen("/dev/null", "w");
    assert_non_null(devnull);
    assert_int_equal(c3d_dump_json(devnull, f, NULL), 0);
    fclose(devnull);
    c3d_close(f);
    free(b);

    /* More warnings than are kept: 100 records with group id 0 are skipped, each with a
     * warning; C3D_MAX_WARNINGS are kept and the rest counted. */
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, 1, "POINT", "", 0);
    c3dt_scalar(&t, 1, "SCALE", 4, -1);
    for (int k = 0; k < 100; k++)
        c3dt_scalar(&t, 0, "ZERO", 2, k);
    b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_int_equal(c3d_warning_count(f, &dropped), C3D_MAX_WARNINGS);
    assert_int_equal(dropped, 100 + 1 - C3D_MAX_WARNINGS); /* + "1 of 1 points have no label" */
    assert_int_equal(c3d_param_count(f), 1);
    c3d_close(f);
    free(b);

    /* A non-finite POINT:SCALE is an error; so is a header that is all 0xFF. */
    c3dt_init(&t, C3D_PROC_INTEL);
    c3dt_group(&t, 1, "POINT", "", 0);
    c3dt_scalar(&t, 1, "SCALE", 4, INFINITY);
    b = c3dt_finish(&t, &sp, &n);
    c3dt_free(&t);
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), C3D_E_MALFORMED);
    memset(b, 0xff, 512);
    probe(b, n);
    free(b);
}

/* A ROTATION:RATE some 1e26 times the point rate (make fuzz-long found it): the ratio of
 * subframes is refused as a limit with the file's own quotient, not converted to a size_t
 * first (out of range: undefined, on x86-64 the value 2^63). */
static void test_rotation_rate_overflow(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = slurp("tests/fuzz/crashes/crash-30349c86f6cdd98403fb991e286c4b7348c33dae", &n);
    assert_non_null(b);
    c3d_file *f = NULL;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), C3D_E_LIMIT);
    assert_null(f);
    assert_non_null(strstr(err.message, "ROTATION ratio 175948486052383254030319616 exceeds 64"));
    free(b);
}

/* Every input that ever crashed the fuzzer. */
static void test_fuzz_crashes(void **state)
{
    (void)state;
    const char *dir = "tests/fuzz/crashes";
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    size_t count = 0;
    g_ok = g_err = 0;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.' || strcmp(e->d_name, "README") == 0)
            continue;
        char p[4096];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        size_t n;
        uint8_t *b = slurp(p, &n);
        assert_non_null(b);
        probe(b, n);
        free(b);
        count++;
    }
    closedir(d);
    fprintf(stderr, "fuzz regressions: %zu inputs replayed\n", count);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_synthetic_extremes),
        cmocka_unit_test(test_fuzz_crashes),
        cmocka_unit_test(test_rotation_rate_overflow),
        cmocka_unit_test(test_truncations),
        cmocka_unit_test(test_corruptions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
