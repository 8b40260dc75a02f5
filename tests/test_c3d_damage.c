/* test_c3d_damage.c - the severity of the C3D reader's warnings (c3d.h, "loses_data").
 *
 * A clean trial is written with the project's writer (importers/c3d_write.c), then damaged
 * byte by byte at positions computed here from the C3D User Guide's layout (parameter
 * record: name length, group id, name, next-record offset, type, dimension count,
 * dimensions, data; point frame: points x 4 values then the analog values), not from the
 * reader: cut inside the data, a lost POINT:LABELS record, POINT:RATE 0, ANALOG:RATE
 * negative, header analog values per frame 65535.  The contract checked: what loses data
 * says so (c3d_data_losses > 0, the warning's loses_data), what only contradicts itself is a
 * warning of its kind that loses nothing, and the clean file has no warning at all.
 *
 * Also c3d_decode_frames(): frames decoded on demand, in ranges, from a metadata-only handle
 * equal bit for bit what a full open decodes (the full decode being the reader's path
 * checked against ezc3d in test_c3d), over every file of the shared corpus when it is
 * present and the generated trial always; and its argument checks.
 *
 * Also the file source (c3d_open_source, c3d_read_frames over pread): the same handle and the
 * same frames as a full open of the same file, over the corpus and the generated trial; and a
 * file truncated by "another process" (ftruncate) after the open and before the frames are
 * read gives C3D_E_IO naming the file and the byte offset, no signal. */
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
#include <strings.h>

#include <fcntl.h>
#include <unistd.h>

#include "c3d.h"
#include "c3d_write.h"
#include "testutil.h"

#define NP 3
#define NA 2
#define NS 4
#define NF 20
#define RATE 250.0

/* A clean float file: NP markers, NA channels at NS samples per frame, NF frames. */
static unsigned char *clean_file(size_t *size)
{
    static float pts[NF * NP * 4], an[NF * NS * NA];
    for (size_t i = 0; i < NF * NP; i++) {
        pts[4 * i] = 10.5f + (float)i;
        pts[4 * i + 1] = -3.25f * (float)i;
        pts[4 * i + 2] = 1000.0f;
        pts[4 * i + 3] = 0.5f;
    }
    for (size_t i = 0; i < NF * NS * NA; i++)
        an[i] = 0.125f * (float)i;
    static const char *const labels[NP] = {"RELB", "RWRA", "RFIN"};
    static const char *const alabels[NA] = {"Fz1", "EMG1"};
    c3dw_trial t = {.point_rate = RATE, .n_frames = NF, .n_points = NP, .point_labels = labels, .points = pts,
                    .n_analog = NA, .analog_samples = NS, .analog_labels = alabels, .analog = an};
    unsigned char *b = NULL;
    c3dw_error e;
    if (c3dw_write_mem(&t, &b, size, &e) != 0)
        fail_msg("writing the clean trial: %s", e.message);
    return b;
}

static c3d_file *open_or_fail(const unsigned char *b, size_t n)
{
    c3d_file *f = NULL;
    c3d_error err;
    if (c3d_open_mem(b, n, NULL, &f, &err) != 0)
        fail_msg("open: offset %llu: %s", (unsigned long long)err.offset, err.message);
    return f;
}

/* Byte offset of the data of parameter group:name in the file, from its record's offset. */
static size_t param_data_at(const c3d_file *f, const char *group, const char *name)
{
    const c3d_param *p = c3d_param_find(f, group, name);
    assert_non_null(p);
    return (size_t)p->offset + 2 + strlen(name) + 2 + 2 + p->n_dims;
}

/* Counts the warnings of code `code` with loses_data == loss. */
static size_t count_warnings(const c3d_file *f, int code, int loss)
{
    size_t n = 0;
    for (size_t i = 0; i < c3d_warning_count(f, NULL); i++) {
        const c3d_warning *w = c3d_warning_at(f, i);
        if (w->code == code && w->loses_data == loss)
            n++;
    }
    return n;
}

static void put_float_le(unsigned char *b, float v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    for (int k = 0; k < 4; k++)
        b[k] = (unsigned char)(u >> (8 * k));
}

static void test_clean_file_has_no_warning(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    c3d_file *f = open_or_fail(b, n);
    assert_int_equal(c3d_get_info(f)->processor, C3D_PROC_INTEL);
    assert_int_equal(c3d_warning_count(f, NULL), 0);
    assert_int_equal(c3d_data_losses(f), 0);
    c3d_close(f);
    free(b);
}

/* Cut 2.5 frames into the data: two complete frames remain, and the warning loses data. */
static void test_cut_data_loses_frames(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    c3d_file *f = open_or_fail(b, n);
    size_t data = (size_t)c3d_get_info(f)->data_offset;
    c3d_close(f);
    size_t frame_bytes = (NP * 4 + NA * NS) * 4;
    /* The writer pads the data to whole 512-byte blocks. */
    assert_true(n >= data + NF * frame_bytes && n - (data + NF * frame_bytes) < 512);
    f = open_or_fail(b, data + 2 * frame_bytes + frame_bytes / 2);
    assert_int_equal(c3d_get_info(f)->n_frames, 2);
    assert_int_equal(c3d_data_losses(f), 1);
    assert_int_equal(count_warnings(f, C3D_W_FRAMES, 1), 1);
    assert_non_null(strstr(c3d_warning_at(f, 0)->message, "2 complete frames of the 20 declared"));
    assert_string_equal(c3d_warning_kind_name(C3D_W_FRAMES), "frames");
    c3d_close(f);
    free(b);
}

/* POINT:LABELS given an invalid type: the record is skipped and every label is lost. */
static void test_lost_labels_lose_data(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    c3d_file *f = open_or_fail(b, n);
    const c3d_param *p = c3d_param_find(f, "POINT", "LABELS");
    assert_non_null(p);
    size_t type_at = (size_t)p->offset + 2 + strlen("LABELS") + 2;
    assert_int_equal((signed char)b[type_at], -1); /* CHAR */
    c3d_close(f);
    b[type_at] = 7;
    f = open_or_fail(b, n);
    assert_true(c3d_data_losses(f) >= 2);
    assert_int_equal(count_warnings(f, C3D_W_PARAM, 1), 1);
    assert_int_equal(count_warnings(f, C3D_W_POINTS, 1), 1);
    assert_string_equal(c3d_points(f)[0].label, "");
    c3d_close(f);
    free(b);
}

/* POINT:RATE 0: the header's rate is used and the contradiction is a warning losing nothing. */
static void test_point_rate_zero_is_a_warning(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    c3d_file *f = open_or_fail(b, n);
    size_t at = param_data_at(f, "POINT", "RATE");
    c3d_close(f);
    put_float_le(b + at, 0.0f);
    f = open_or_fail(b, n);
    assert_true(fabs(c3d_get_info(f)->point_rate - RATE) < 1e-9);
    assert_int_equal(count_warnings(f, C3D_W_RATE, 0), 1);
    assert_int_equal(c3d_data_losses(f), 0);
    assert_int_equal(c3d_get_info(f)->n_frames, NF);
    c3d_close(f);
    free(b);
}

/* ANALOG:RATE -1000: point rate x samples is used, with a warning losing nothing. */
static void test_analog_rate_negative_is_a_warning(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    c3d_file *f = open_or_fail(b, n);
    size_t at = param_data_at(f, "ANALOG", "RATE");
    c3d_close(f);
    put_float_le(b + at, -1000.0f);
    f = open_or_fail(b, n);
    assert_true(fabs(c3d_get_info(f)->analog_rate - RATE * NS) < 1e-9);
    assert_int_equal(count_warnings(f, C3D_W_RATE, 0), 1);
    assert_int_equal(c3d_data_losses(f), 0);
    c3d_close(f);
    free(b);
}

/* Header word 3 (bytes 5-6, analog values per frame) 65535: ANALOG:USED and the data settle
 * the layout; the contradiction is a warning losing nothing. */
static void test_header_analog_65535_is_a_warning(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    assert_int_equal(b[4] | b[5] << 8, NA * NS);
    b[4] = b[5] = 0xff;
    c3d_file *f = open_or_fail(b, n);
    assert_int_equal(c3d_get_info(f)->n_analog, NA);
    assert_int_equal(c3d_get_info(f)->analog_samples, NS);
    assert_int_equal(c3d_get_info(f)->n_frames, NF);
    assert_int_equal(count_warnings(f, C3D_W_ANALOG, 0), 1);
    assert_int_equal(c3d_data_losses(f), 0);
    c3d_close(f);
    free(b);
}

/* Decodes all frames of b in ranges of `block` frames and compares with a full open. */
static void compare_ranges(const unsigned char *b, size_t n, size_t block, const char *what)
{
    c3d_file *full = NULL, *meta = NULL;
    c3d_error err;
    if (c3d_open_mem(b, n, NULL, &full, &err) != 0)
        return; /* files the reader refuses are test_c3d_malformed's */
    c3d_options mo = {.flags = C3D_OPEN_METADATA_ONLY};
    assert_int_equal(c3d_open_mem(b, n, &mo, &meta, &err), 0);
    const c3d_info *in = c3d_get_info(full);
    assert_int_equal(c3d_get_info(meta)->n_frames, in->n_frames);
    size_t np = in->n_points, pv = in->n_analog * in->analog_samples;
    c3d_frames_out o = {
        .xyz = malloc((block * np * 3 + 1) * sizeof(float)), .residual = malloc((block * np + 1) * sizeof(float)),
        .cameras = malloc(block * np + 1), .flags = malloc(block * np + 1),
        .fourth = malloc((block * np + 1) * sizeof(float)), .analog_raw = malloc((block * pv + 1) * sizeof(float)),
        .analog_scaled = malloc((block * pv + 1) * sizeof(float))};
    assert_true(o.xyz && o.residual && o.cameras && o.flags && o.fourth && o.analog_raw && o.analog_scaled);
    for (size_t first = 0; first < in->n_frames; first += block) {
        size_t count = in->n_frames - first < block ? in->n_frames - first : block;
        assert_int_equal(c3d_decode_frames(meta, b, n, first, count, &o), 0);
        size_t s0 = first * np, ns = count * np;
        if (ns) {
            if (memcmp(o.xyz, c3d_point_xyz(full) + 3 * s0, ns * 3 * sizeof(float)) ||
                memcmp(o.residual, c3d_point_residual(full) + s0, ns * sizeof(float)) ||
                memcmp(o.cameras, c3d_point_cameras(full) + s0, ns) || memcmp(o.flags, c3d_point_flags(full) + s0, ns) ||
                memcmp(o.fourth, c3d_point_fourth(full) + s0, ns * sizeof(float)))
                fail_msg("%s: points of frames %zu..%zu differ", what, first, first + count);
        }
        size_t a0 = first * pv, na = count * pv;
        if (na && (memcmp(o.analog_raw, c3d_analog_raw(full) + a0, na * sizeof(float)) ||
                   memcmp(o.analog_scaled, c3d_analog_scaled(full) + a0, na * sizeof(float))))
            fail_msg("%s: analog of frames %zu..%zu differs", what, first, first + count);
    }
    free(o.xyz);
    free(o.residual);
    free(o.cameras);
    free(o.flags);
    free(o.fourth);
    free(o.analog_raw);
    free(o.analog_scaled);
    c3d_close(full);
    c3d_close(meta);
}

/* Opens path through the file source and compares handle and frames (read in blocks of
 * `block`) with a full open of the bytes b (n of them) of the same file. */
static void compare_source(const char *path, const unsigned char *b, size_t n, size_t block)
{
    c3d_file *full = NULL, *src_f = NULL;
    c3d_error err, serr;
    int frc = c3d_open_mem(b, n, NULL, &full, &err);
    int fd = open(path, O_RDONLY);
    assert_true(fd >= 0);
    c3d_file_source fs;
    assert_int_equal(c3d_file_source_init(&fs, fd, path, &serr), 0);
    assert_int_equal(fs.src.size, n);
    int src_rc = c3d_open_source(&fs.src, NULL, &src_f, &serr);
    assert_int_equal(src_rc, frc); /* the same verdict, and for a refusal the same words */
    if (frc != 0) {
        assert_int_equal(serr.offset, err.offset);
        assert_string_equal(serr.message, err.message);
        close(fd);
        return;
    }
    const c3d_info *in = c3d_get_info(full), *si = c3d_get_info(src_f);
    assert_int_equal(si->n_frames, in->n_frames);
    assert_int_equal(si->n_points, in->n_points);
    assert_int_equal(si->n_analog, in->n_analog);
    assert_int_equal(si->data_offset, in->data_offset);
    assert_int_equal(c3d_param_count(src_f), c3d_param_count(full));
    size_t d1, d2;
    assert_int_equal(c3d_warning_count(src_f, &d1), c3d_warning_count(full, &d2));
    assert_int_equal(d1, d2);
    for (size_t i = 0; i < c3d_warning_count(full, NULL); i++)
        assert_string_equal(c3d_warning_at(src_f, i)->message, c3d_warning_at(full, i)->message);
    const c3d_rotation_info *ri = c3d_rotation_info_of(full);
    if (ri->n_rotations) {
        size_t nv = in->n_frames * ri->ratio * ri->n_rotations * C3D_ROTATION_FLOATS;
        assert_memory_equal(c3d_rotations(src_f), c3d_rotations(full), nv * sizeof(float));
    }
    size_t np = in->n_points, pv = in->n_analog * in->analog_samples;
    c3d_frames_out o = {
        .xyz = malloc((block * np * 3 + 1) * sizeof(float)), .residual = malloc((block * np + 1) * sizeof(float)),
        .cameras = malloc(block * np + 1), .flags = malloc(block * np + 1),
        .fourth = malloc((block * np + 1) * sizeof(float)), .analog_raw = malloc((block * pv + 1) * sizeof(float)),
        .analog_scaled = malloc((block * pv + 1) * sizeof(float))};
    assert_true(o.xyz && o.residual && o.cameras && o.flags && o.fourth && o.analog_raw && o.analog_scaled);
    for (size_t first = 0; first < in->n_frames; first += block) {
        size_t count = in->n_frames - first < block ? in->n_frames - first : block;
        assert_int_equal(c3d_read_frames(src_f, &fs.src, first, count, &o, &serr), 0);
        size_t s0 = first * np, ns = count * np;
        if (ns && (memcmp(o.xyz, c3d_point_xyz(full) + 3 * s0, ns * 3 * sizeof(float)) ||
                   memcmp(o.residual, c3d_point_residual(full) + s0, ns * sizeof(float)) ||
                   memcmp(o.flags, c3d_point_flags(full) + s0, ns)))
            fail_msg("%s: points of frames %zu..%zu read from the file differ", path, first, first + count);
        size_t a0 = first * pv, na = count * pv;
        if (na && memcmp(o.analog_scaled, c3d_analog_scaled(full) + a0, na * sizeof(float)))
            fail_msg("%s: analog of frames %zu..%zu read from the file differs", path, first, first + count);
    }
    free(o.xyz);
    free(o.residual);
    free(o.cameras);
    free(o.flags);
    free(o.fourth);
    free(o.analog_raw);
    free(o.analog_scaled);
    c3d_close(full);
    c3d_close(src_f);
    close(fd);
}

static size_t corpus_walk(const char *dir)
{
    size_t files = 0;
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        size_t len = strlen(e->d_name);
        if (len > 4 && !strcasecmp(e->d_name + len - 4, ".c3d")) {
            size_t n;
            char *b = tu_read_file(p, &n);
            if (b) {
                compare_ranges((const unsigned char *)b, n, 7, p);
                compare_ranges((const unsigned char *)b, n, 1000, p);
                compare_source(p, (const unsigned char *)b, n, 256);
                free(b);
                files++;
            }
        } else {
            files += corpus_walk(p);
        }
    }
    closedir(d);
    return files;
}

static void test_decode_frames_equals_full_open(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    compare_ranges(b, n, 3, "generated");
    compare_ranges(b, n, NF, "generated");
    free(b);
    char dir[400];
    if (tu_shared_path(dir, sizeof dir, "data/c3d")) {
        size_t files = corpus_walk(dir);
        assert_true(files >= 80);
    } else {
        fprintf(stderr, "note: %s not found; the shared corpus part is skipped\n", dir);
    }
}

static int write_file(const char *path, const unsigned char *b, size_t n)
{
    FILE *o = fopen(path, "wb");
    if (!o)
        return -1;
    int bad = fwrite(b, 1, n, o) != n;
    return (fclose(o) != 0 || bad) ? -1 : 0;
}

/* The generated trial through the file source equals its full open. */
static void test_file_source_equals_full_open(void **state)
{
    (void)state;
    char dir[256], path[300];
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "c3dsrc"), 0);
    snprintf(path, sizeof path, "%s/clean.c3d", dir);
    size_t n;
    unsigned char *b = clean_file(&n);
    assert_int_equal(write_file(path, b, n), 0);
    compare_source(path, b, n, 3);
    compare_source(path, b, n, NF);
    free(b);
    tu_rmtree(dir);
}

/* Another process truncates the file after it was opened: the frames past the new end are
 * an error naming the file and the byte where it now ends, those before it still read; a cut
 * before the parameters are read fails the open the same way.  No signal either time. */
static void test_truncated_while_reading(void **state)
{
    (void)state;
    char dir[256], path[300];
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "c3dcut"), 0);
    snprintf(path, sizeof path, "%s/cut.c3d", dir);
    size_t n;
    unsigned char *b = clean_file(&n);
    assert_int_equal(write_file(path, b, n), 0);

    int fd = open(path, O_RDONLY);
    assert_true(fd >= 0);
    c3d_file_source fs;
    c3d_error err;
    assert_int_equal(c3d_file_source_init(&fs, fd, path, &err), 0);
    c3d_file *f = NULL;
    assert_int_equal(c3d_open_source(&fs.src, NULL, &f, &err), 0);
    const c3d_info *in = c3d_get_info(f);
    assert_int_equal(in->n_frames, NF);
    size_t frame = (size_t)(in->data_bytes / NF);
    off_t cut = (off_t)(in->data_offset + 5 * frame + frame / 2); /* inside frame 5 */
    assert_int_equal(truncate(path, cut), 0);

    static float xyz[NF * NP * 3], res[NF * NP], fourth[NF * NP], raw[NF * NS * NA], sc[NF * NS * NA];
    static uint8_t cam[NF * NP], fl[NF * NP];
    c3d_frames_out o = {xyz, res, cam, fl, fourth, raw, sc};
    assert_int_equal(c3d_read_frames(f, &fs.src, 0, 5, &o, &err), 0); /* frames 0-4 are all there */
    assert_true(fabsf(xyz[3 * 1] - 11.5f) < 1e-3f);                  /* frame 0, point 1 as written */
    memset(&err, 0, sizeof err);
    assert_int_equal(c3d_read_frames(f, &fs.src, 0, NF, &o, &err), C3D_E_IO);
    assert_int_equal(err.code, C3D_E_IO);
    assert_int_equal(err.offset, (uint64_t)cut);
    assert_non_null(strstr(err.message, path));
    char at[64];
    snprintf(at, sizeof at, "ends at byte %lld", (long long)cut);
    assert_non_null(strstr(err.message, at));
    c3d_close(f);

    /* Cut to 600 bytes (inside the parameter section) after the size was taken. */
    assert_int_equal(write_file(path, b, n), 0);
    assert_int_equal(c3d_file_source_init(&fs, fd, path, &err), 0);
    assert_int_equal(fs.src.size, n);
    assert_int_equal(truncate(path, 600), 0);
    f = NULL;
    assert_int_equal(c3d_open_source(&fs.src, NULL, &f, &err), C3D_E_IO);
    assert_null(f);
    assert_int_equal(err.offset, 600);
    assert_non_null(strstr(err.message, path));
    close(fd);
    free(b);
    tu_rmtree(dir);
}

/* A file of 1 frame and 100 segment poses whose POINT:FRAMES is made 65,534: the poses of
 * the frames the file does not hold would take 445 MB for a file of 10 KB.  The poses are left
 * out with a data-losing warning instead of being allocated and filled. */
static void test_rotation_filler_bounded(void **state)
{
    (void)state;
    enum { NRS = 100 };
    static char names[NRS][16];
    static const char *labels[NRS];
    for (int i = 0; i < NRS; i++) {
        snprintf(names[i], sizeof names[i], "S%d", i);
        labels[i] = names[i];
    }
    static float rot[NRS * 17];
    c3dw_trial t = {.point_rate = 100, .n_frames = 1, .n_rotations = NRS, .rotation_labels = labels, .rotations = rot};
    unsigned char *b = NULL;
    size_t n = 0;
    c3dw_error e;
    assert_int_equal(c3dw_write_mem(&t, &b, &n, &e), 0);
    c3d_file *f = NULL;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_int_equal(c3d_rotation_info_of(f)->n_rotations, NRS); /* as written: poses kept */
    assert_non_null(c3d_rotations(f));
    /* POINT:FRAMES, an INT of one dimension: record = name length, group id, name, next
     * offset (2), type, dimension count, dimension, then the value (C3D User Guide). */
    const c3d_param *p = c3d_param_find(f, "POINT", "FRAMES");
    assert_non_null(p);
    assert_int_equal(p->type, C3D_TYPE_INT);
    size_t o = (size_t)p->offset, nlen = (size_t)abs((signed char)b[o]);
    assert_int_equal(b[o + 2 + nlen + 3], 1);
    size_t d = o + 2 + nlen + 2 + 1 + 1 + 1;
    assert_int_equal(b[d] | b[d + 1] << 8, 1);
    c3d_close(f);
    b[d] = 0xfe; /* 65534 as the unsigned 16-bit count POINT:FRAMES is */
    b[d + 1] = 0xff;
    f = NULL;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &err), 0);
    assert_int_equal(c3d_get_info(f)->n_frames, 65534);
    assert_int_equal(c3d_rotation_info_of(f)->n_rotations, 0);
    assert_null(c3d_rotations(f));
    assert_true(c3d_data_losses(f) >= 1);
    int found = 0;
    for (size_t i = 0; i < c3d_warning_count(f, NULL); i++)
        found |= strstr(c3d_warning_at(f, i)->message, "the poses are left out") != NULL;
    assert_true(found);
    c3d_close(f);
    free(b);
}

static void test_decode_frames_checks_arguments(void **state)
{
    (void)state;
    size_t n;
    unsigned char *b = clean_file(&n);
    c3d_options mo = {.flags = C3D_OPEN_METADATA_ONLY};
    c3d_file *f = NULL;
    c3d_error err;
    assert_int_equal(c3d_open_mem(b, n, &mo, &f, &err), 0);
    assert_null(c3d_point_xyz(f));
    static float xyz[NF * NP * 3], res[NF * NP], fourth[NF * NP], raw[NF * NS * NA], sc[NF * NS * NA];
    static uint8_t cam[NF * NP], fl[NF * NP];
    c3d_frames_out o = {xyz, res, cam, fl, fourth, raw, sc};
    assert_int_equal(c3d_decode_frames(f, b, n, NF - 2, 3, &o), C3D_E_ARG);  /* past the end */
    assert_int_equal(c3d_decode_frames(f, b, n - 600, 0, 1, &o), C3D_E_ARG); /* bytes too short */
    c3d_frames_out no_points = o;
    no_points.flags = NULL;
    assert_int_equal(c3d_decode_frames(f, b, n, 0, 1, &no_points), C3D_E_ARG);
    assert_int_equal(c3d_decode_frames(NULL, b, n, 0, 1, &o), C3D_E_ARG);
    assert_int_equal(c3d_decode_frames(f, b, n, NF, 0, &o), 0); /* an empty range at the end */
    assert_int_equal(c3d_decode_frames(f, b, n, 5, 2, &o), 0);
    /* Frame 5, point 1: x = 10.5 + (5 x NP + 1), as clean_file wrote it. */
    assert_true(fabsf(xyz[3 * 1] - (10.5f + (float)(5 * NP + 1))) < 1e-3f);
    c3d_close(f);
    free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_file_has_no_warning),
        cmocka_unit_test(test_cut_data_loses_frames),
        cmocka_unit_test(test_lost_labels_lose_data),
        cmocka_unit_test(test_point_rate_zero_is_a_warning),
        cmocka_unit_test(test_analog_rate_negative_is_a_warning),
        cmocka_unit_test(test_header_analog_65535_is_a_warning),
        cmocka_unit_test(test_decode_frames_equals_full_open),
        cmocka_unit_test(test_decode_frames_checks_arguments),
        cmocka_unit_test(test_file_source_equals_full_open),
        cmocka_unit_test(test_truncated_while_reading),
        cmocka_unit_test(test_rotation_filler_bounded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
