/* c3d_testfile.h - a small C3D builder for the reader's tests (test_c3d, test_c3d_malformed).
 *
 * Written from the C3D User Guide independently of importers/c3d.c (and of the project's
 * writer): it lays out the header block, parameter records and frames byte by byte for any
 * processor type, so a test can state what a file holds and check what the reader returns.
 * Test-only code: allocation failures abort. */
#ifndef PITCHLAB_C3D_TESTFILE_H
#define PITCHLAB_C3D_TESTFILE_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "c3d.h"

typedef struct c3dt {
    c3d_processor proc;
    uint8_t *b;   /* parameter records being built */
    size_t n, cap;
    size_t last_off; /* position of the last record's next-offset field, or SIZE_MAX */
} c3dt;

typedef struct c3dt_spec {
    int is_float;
    float scale;          /* header scale (POINT:SCALE is added by the caller) */
    size_t np, na, ns, nframes;
    unsigned first_frame, last_frame; /* header words 4 and 5 */
    float rate;
    const float *xyz;     /* np * nframes * 3, in stored units (integers for int files) */
    const float *fourth;  /* np * nframes stored 4th values */
    const float *analog;  /* nframes * ns * na stored values */
    size_t n_events;      /* header events (at most 18) */
    const float *ev_times;
    const char *const *ev_labels;
    const uint8_t *ev_display;
    unsigned extra_param_blocks; /* spare blocks after the parameters */
} c3dt_spec;

static void c3dt_grow(uint8_t **b, size_t *cap, size_t need)
{
    if (need <= *cap)
        return;
    size_t c = *cap ? *cap : 1024;
    while (c < need)
        c *= 2;
    *b = realloc(*b, c);
    if (!*b)
        abort();
    *cap = c;
}

static void c3dt_put(c3dt *t, const void *p, size_t k)
{
    c3dt_grow(&t->b, &t->cap, t->n + k);
    memcpy(t->b + t->n, p, k);
    t->n += k;
}

static void c3dt_enc16(c3d_processor proc, uint8_t *o, unsigned v)
{
    if (proc == C3D_PROC_MIPS) {
        o[0] = (uint8_t)(v >> 8);
        o[1] = (uint8_t)v;
    } else {
        o[0] = (uint8_t)v;
        o[1] = (uint8_t)(v >> 8);
    }
}

/* IEEE single for Intel and MIPS; for DEC the VAX F-float: four times the IEEE value (bias
 * 129 against 127) with the two 16-bit halves exchanged. */
static void c3dt_encf(c3d_processor proc, uint8_t *o, float v)
{
    uint32_t u;
    if (proc == C3D_PROC_DEC) {
        float w = v * 4.0f;
        memcpy(&u, &w, 4);
        if (v == 0.0f)
            u = 0;
        o[0] = (uint8_t)(u >> 16);
        o[1] = (uint8_t)(u >> 24);
        o[2] = (uint8_t)u;
        o[3] = (uint8_t)(u >> 8);
        return;
    }
    memcpy(&u, &v, 4);
    if (proc == C3D_PROC_MIPS) {
        o[0] = (uint8_t)(u >> 24);
        o[1] = (uint8_t)(u >> 16);
        o[2] = (uint8_t)(u >> 8);
        o[3] = (uint8_t)u;
    } else {
        o[0] = (uint8_t)u;
        o[1] = (uint8_t)(u >> 8);
        o[2] = (uint8_t)(u >> 16);
        o[3] = (uint8_t)(u >> 24);
    }
}

static void c3dt_init(c3dt *t, c3d_processor proc)
{
    memset(t, 0, sizeof *t);
    t->proc = proc;
    t->last_off = SIZE_MAX;
}

static void c3dt_free(c3dt *t)
{
    free(t->b);
    t->b = NULL;
}

/* Starts a record: name length (negative = locked), group id, name, next-offset field
 * (patched when the following record starts). */
static void c3dt_record(c3dt *t, int gid, const char *name, int locked)
{
    if (t->last_off != SIZE_MAX)
        c3dt_enc16(t->proc, t->b + t->last_off, (unsigned)(t->n - t->last_off));
    int len = (int)strlen(name);
    uint8_t h[2] = {(uint8_t)(int8_t)(locked ? -len : len), (uint8_t)(int8_t)gid};
    c3dt_put(t, h, 2);
    c3dt_put(t, name, (size_t)len);
    t->last_off = t->n;
    uint8_t z[2] = {0, 0};
    c3dt_put(t, z, 2);
}

static void c3dt_desc(c3dt *t, const char *desc)
{
    uint8_t l = (uint8_t)strlen(desc);
    c3dt_put(t, &l, 1);
    c3dt_put(t, desc, l);
}

static void c3dt_group(c3dt *t, int id, const char *name, const char *desc, int locked)
{
    c3dt_record(t, -id, name, locked);
    c3dt_desc(t, desc);
}

/* A numeric parameter: type 1, 2 or 4, dims (ndims may be 0 for a scalar), values in
 * first-dimension-fastest order. */
static void c3dt_num(c3dt *t, int gid, const char *name, int type, size_t ndims,
                     const size_t *dims, const double *vals, int locked, const char *desc)
{
    c3dt_record(t, gid, name, locked);
    uint8_t h[2] = {(uint8_t)(int8_t)type, (uint8_t)ndims};
    c3dt_put(t, h, 2);
    size_t count = 1;
    for (size_t k = 0; k < ndims; k++) {
        uint8_t d = (uint8_t)dims[k];
        c3dt_put(t, &d, 1);
        count *= dims[k];
    }
    for (size_t i = 0; i < count; i++) {
        uint8_t o[4];
        if (type == 1) {
            o[0] = (uint8_t)(int8_t)vals[i];
            c3dt_put(t, o, 1);
        } else if (type == 2) {
            c3dt_enc16(t->proc, o, (unsigned)(int)vals[i] & 0xffffu);
            c3dt_put(t, o, 2);
        } else {
            c3dt_encf(t->proc, o, (float)vals[i]);
            c3dt_put(t, o, 4);
        }
    }
    c3dt_desc(t, desc);
}

static void c3dt_scalar(c3dt *t, int gid, const char *name, int type, double v)
{
    c3dt_num(t, gid, name, type, 0, NULL, &v, 0, "");
}

/* A CHAR parameter of count strings of len bytes each (blank-padded). */
static void c3dt_str(c3dt *t, int gid, const char *name, size_t len, size_t count,
                     const char *const *s)
{
    c3dt_record(t, gid, name, 0);
    uint8_t h[4] = {(uint8_t)(int8_t)-1, 2, (uint8_t)len, (uint8_t)count};
    c3dt_put(t, h, 4);
    for (size_t i = 0; i < count; i++)
        for (size_t k = 0; k < len; k++) {
            size_t sl = strlen(s[i]);
            char c = k < sl ? s[i][k] : ' ';
            c3dt_put(t, &c, 1);
        }
    c3dt_desc(t, "");
}

/* Lays out the file: header block, parameter blocks (records built so far, then a
 * terminating zero-length name), data.  Returns a malloc'd buffer and its size. */
static uint8_t *c3dt_finish(c3dt *t, const c3dt_spec *sp, size_t *size)
{
    uint8_t end[2] = {0, 0};
    c3dt_put(t, end, 2);
    size_t pbytes = 4 + t->n;
    size_t pblocks = (pbytes + 511) / 512 + sp->extra_param_blocks;
    size_t vw = sp->is_float ? 4 : 2;
    size_t frame_vals = sp->np * 4 + sp->na * sp->ns;
    size_t dbytes = frame_vals * vw * sp->nframes;
    size_t total = 512 * (1 + pblocks) + ((dbytes + 511) / 512) * 512;
    uint8_t *b = calloc(1, total ? total : 1);
    if (!b)
        abort();
    c3d_processor pr = t->proc;
    b[0] = 2;
    b[1] = 0x50;
    c3dt_enc16(pr, b + 2, (unsigned)sp->np);
    c3dt_enc16(pr, b + 4, (unsigned)(sp->na * sp->ns));
    c3dt_enc16(pr, b + 6, sp->first_frame);
    c3dt_enc16(pr, b + 8, sp->last_frame);
    c3dt_enc16(pr, b + 10, 10);
    c3dt_encf(pr, b + 12, sp->scale);
    c3dt_enc16(pr, b + 16, (unsigned)(2 + pblocks));
    c3dt_enc16(pr, b + 18, (unsigned)sp->ns);
    c3dt_encf(pr, b + 20, sp->rate);
    if (sp->n_events) {
        c3dt_enc16(pr, b + 298, 0x3039);
        c3dt_enc16(pr, b + 300, (unsigned)sp->n_events);
        for (size_t i = 0; i < sp->n_events; i++) {
            c3dt_encf(pr, b + 304 + 4 * i, sp->ev_times[i]);
            b[376 + i] = sp->ev_display[i];
            for (size_t k = 0; k < 4; k++) {
                size_t sl = strlen(sp->ev_labels[i]);
                b[396 + 4 * i + k] = (uint8_t)(k < sl ? sp->ev_labels[i][k] : ' ');
            }
        }
    }
    uint8_t *p = b + 512;
    p[0] = 1;
    p[1] = 0x50;
    p[2] = (uint8_t)pblocks;
    p[3] = (uint8_t)pr;
    memcpy(p + 4, t->b, t->n);
    uint8_t *d = b + 512 * (1 + pblocks);
    for (size_t fr = 0; fr < sp->nframes; fr++) {
        for (size_t i = 0; i < sp->np; i++) {
            size_t s = fr * sp->np + i;
            for (size_t a = 0; a < 4; a++) {
                float v = a < 3 ? sp->xyz[3 * s + a] : sp->fourth[s];
                if (sp->is_float) {
                    c3dt_encf(pr, d, v);
                    d += 4;
                } else {
                    c3dt_enc16(pr, d, (unsigned)(int)v & 0xffffu);
                    d += 2;
                }
            }
        }
        for (size_t k = 0; k < sp->ns * sp->na; k++) {
            float v = sp->analog[fr * sp->ns * sp->na + k];
            if (sp->is_float) {
                c3dt_encf(pr, d, v);
                d += 4;
            } else {
                c3dt_enc16(pr, d, (unsigned)(long)v & 0xffffu);
                d += 2;
            }
        }
    }
    *size = total;
    return b;
}

#endif
