/* c3d.c - the C3D reader: header block, parameter section, point and analog data.
 *
 * Implements c3d.h after c3d.org's "The C3D File Format User Guide" (header words,
 * parameter records, 3-D data in integer and floating-point form, analog data, the
 * processor types).  Checking follows STYLE.md "Untrusted input": magic, then processor
 * type, then every size; each count and offset is compared with the bytes that exist, in
 * 64-bit arithmetic, before it is used, and nothing is allocated that the file's own size
 * does not bound.  Data is decoded once, at open, in loops specialised by processor type
 * and storage so that the per-sample work is a load, a shift and a multiply.
 */
#include "c3d_int.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stddef.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- messages ---------------------------------------------------------------------------- */

static const char *const c3d_messages[C3D_STATUS_COUNT] = {
    [C3D_OK] = "success",
    [C3D_E_NOMEM] = "out of memory",
    [C3D_E_IO] = "cannot read the file",
    [C3D_E_TRUNCATED] = "file is truncated",
    [C3D_E_MALFORMED] = "file is not a valid C3D file",
    [C3D_E_UNSUPPORTED] = "C3D feature not supported",
    [C3D_E_LIMIT] = "C3D file exceeds a size limit of the reader",
    [C3D_E_ARG] = "invalid argument",
    [C3D_E_NOT_FOUND] = "not found",
    [C3D_E_TYPE] = "parameter has another type",
};

const char *c3d_strerror(int code)
{
    if (code < 0 || code >= C3D_STATUS_COUNT || !c3d_messages[code])
        return "unknown C3D status code";
    return c3d_messages[code];
}

const char *c3d_type_name(int type)
{
    switch (type) {
    case C3D_TYPE_CHAR: return "CHAR";
    case C3D_TYPE_BYTE: return "BYTE";
    case C3D_TYPE_INT: return "INT";
    case C3D_TYPE_FLOAT: return "FLOAT";
    default: return "unknown";
    }
}

const char *c3d_point_kind_name(c3d_point_kind k)
{
    switch (k) {
    case C3D_POINT_MARKER: return "marker";
    case C3D_POINT_ANGLE: return "angle";
    case C3D_POINT_FORCE: return "force";
    case C3D_POINT_MOMENT: return "moment";
    case C3D_POINT_POWER: return "power";
    case C3D_POINT_SCALAR: return "scalar";
    case C3D_POINT_REACTION: return "reaction";
    default: return "unknown";
    }
}

/* ---- arena ------------------------------------------------------------------------------- */

#define C3D_ALIGN 16u

static size_t chunk_header_size(void)
{
    return (sizeof(c3d_arena_chunk) + C3D_ALIGN - 1) & ~(size_t)(C3D_ALIGN - 1);
}

/* Returns n zeroed bytes owned by f aligned to align (a power of two up to C3D_ALIGN), or
 * NULL when memory runs out.  Strings ask for alignment 1, so that the many one-letter
 * entries of a CHAR array cost their bytes, not a 16-byte slot each. */
static void *arena_alloc_aligned(c3d_file *f, size_t n, size_t align)
{
    c3d_arena_chunk *c = f->arena;
    size_t start = c ? (c->used + align - 1) & ~(align - 1) : 0;
    if (!c || start > c->size || c->size - start < n) {
        size_t size = n > C3D_ARENA_CHUNK ? n : C3D_ARENA_CHUNK;
        if (size > SIZE_MAX - chunk_header_size())
            return NULL;
        c = malloc(chunk_header_size() + size);
        if (!c)
            return NULL;
        c->next = f->arena;
        c->used = 0;
        c->size = size;
        f->arena = c;
        start = 0;
    }
    void *p = (unsigned char *)c + chunk_header_size() + start;
    c->used = start + n;
    memset(p, 0, n);
    return p;
}

static void *arena_alloc(c3d_file *f, size_t n)
{
    return arena_alloc_aligned(f, n, C3D_ALIGN);
}

/* Copies n bytes into a NUL-terminated arena string with trailing blanks and NULs removed. */
static const char *arena_str(c3d_file *f, const uint8_t *s, size_t n)
{
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == 0 || s[n - 1] == '\t' || s[n - 1] == '\r'
                     || s[n - 1] == '\n'))
        n--;
    if (n == 0)
        return ""; /* every empty string is the same one */
    char *d = arena_alloc_aligned(f, n + 1, 1);
    if (!d)
        return NULL;
    if (n)
        memcpy(d, s, n);
    d[n] = 0;
    return d;
}

/* ---- the decoding context ------------------------------------------------------------------- */

typedef struct rd {
    const uint8_t *p;  /* the bytes read so far: all of them, or the prefix a source gave */
    uint64_t n;        /* the file's size */
    uint64_t plen;     /* bytes at p (n unless the bytes come from a source) */
    const c3d_source *src; /* NULL: p holds the whole file */
    c3d_processor proc;
    c3d_file *f;
    c3d_error *err;
    int status;
    uint64_t empty_budget; /* zero-length CHAR strings still allowed (C3D_MAX_EMPTY_STRINGS) */
} rd;

__attribute__((format(printf, 4, 5)))
static int fail(rd *r, int code, uint64_t offset, const char *fmt, ...)
{
    r->status = code;
    if (r->err) {
        r->err->code = code;
        r->err->offset = offset;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(r->err->message, sizeof r->err->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* The two severities of a warning (c3d_warning.loses_data). */
enum { C3D_NOTE = 0, C3D_LOSS = 1 };

__attribute__((format(printf, 5, 6)))
static void warn(rd *r, int code, int loss, uint64_t offset, const char *fmt, ...)
{
    c3d_file *f = r->f;
    if (loss)
        f->n_losses++;
    if (f->n_warnings >= C3D_MAX_WARNINGS) {
        f->warnings_dropped++;
        return;
    }
    size_t i = f->n_warnings++;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(f->warn_text[i], C3D_WARN_MSG, fmt, ap);
    va_end(ap);
    f->warnings[i].code = code;
    f->warnings[i].loses_data = loss;
    f->warnings[i].offset = offset;
    f->warnings[i].message = f->warn_text[i];
}

/* Multi-byte fields by processor type.  Callers have checked that the bytes exist. */
static inline uint16_t get_u16(const uint8_t *b, c3d_processor proc)
{
    if (proc == C3D_PROC_MIPS)
        return (uint16_t)((unsigned)b[0] << 8 | b[1]);
    return (uint16_t)((unsigned)b[1] << 8 | b[0]);
}

static inline int16_t get_i16(const uint8_t *b, c3d_processor proc)
{
    return (int16_t)get_u16(b, proc);
}

static inline float bits_to_float(uint32_t u)
{
    float v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static inline float float_le(const uint8_t *b)
{
    return bits_to_float((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16
                         | (uint32_t)b[3] << 24);
}

static inline float float_be(const uint8_t *b)
{
    return bits_to_float((uint32_t)b[3] | (uint32_t)b[2] << 8 | (uint32_t)b[1] << 16
                         | (uint32_t)b[0] << 24);
}

/* VAX F-float: the 16-bit halves of an IEEE-like word in swapped order, exponent bias 129
 * instead of 127 (a hidden bit of 0.1 binary), and no denormals, infinities or NaNs.  The
 * word is rearranged to IEEE order; the exponent is lowered by 2 when that keeps it
 * normal, otherwise the value is built exactly with ldexpf.  Exponent 0 is zero (the
 * "reserved operand" with the sign set is taken as zero as well). */
static inline float float_dec(const uint8_t *b)
{
    uint32_t u = (uint32_t)b[2] | (uint32_t)b[3] << 8 | (uint32_t)b[0] << 16
                 | (uint32_t)b[1] << 24;
    uint32_t e = (u >> 23) & 0xffu;
    if (e > 2)
        return bits_to_float(u - (2u << 23));
    if (e == 0)
        return 0.0f;
    float m = ldexpf((float)((u & 0x7fffffu) | 0x800000u), (int)e - 152);
    return (u >> 31) ? -m : m;
}

static inline float get_f32(const uint8_t *b, c3d_processor proc)
{
    switch (proc) {
    case C3D_PROC_DEC: return float_dec(b);
    case C3D_PROC_MIPS: return float_be(b);
    default: return float_le(b);
    }
}

/* ---- parameters ------------------------------------------------------------------------------ */

static int ascii_ieq(const char *a, const char *b)
{
    for (;; a++, b++) {
        unsigned char x = (unsigned char)*a, y = (unsigned char)*b;
        if (x >= 'a' && x <= 'z')
            x = (unsigned char)(x - 32);
        if (y >= 'a' && y <= 'z')
            y = (unsigned char)(y - 32);
        if (x != y)
            return 0;
        if (!x)
            return 1;
    }
}

/* FNV-1a over GROUP ':' NAME, upper-cased, so that lookups are case-insensitive. */
static uint32_t param_hash(const char *group, const char *name)
{
    uint32_t h = 2166136261u;
    for (int part = 0; part < 2; part++) {
        for (const unsigned char *p = (const unsigned char *)(part ? name : group); *p; p++) {
            unsigned c = *p;
            if (c >= 'a' && c <= 'z')
                c -= 32;
            h = (h ^ c) * 16777619u;
        }
        h = (h ^ ':') * 16777619u;
    }
    return h;
}

/* Open-addressing index from GROUP:NAME to the last record of that name, so lookups do
 * not grow with the number of records (thousands in Vicon files, more in damaged ones). */
static int build_index(rd *r)
{
    c3d_file *f = r->f;
    size_t cap = 16;
    while (cap < 2 * f->n_params)
        cap *= 2;
    f->pindex = arena_alloc(f, cap * sizeof *f->pindex);
    if (!f->pindex)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for the parameter index");
    f->pindex_mask = cap - 1;
    for (size_t i = 0; i < cap; i++)
        f->pindex[i] = UINT32_MAX;
    for (size_t i = 0; i < f->n_params; i++) {
        const c3d_param *p = &f->params[i];
        size_t h = param_hash(p->group, p->name) & f->pindex_mask;
        while (f->pindex[h] != UINT32_MAX) {
            const c3d_param *q = &f->params[f->pindex[h]];
            if (ascii_ieq(q->name, p->name) && ascii_ieq(q->group, p->group))
                break;
            h = (h + 1) & f->pindex_mask;
        }
        f->pindex[h] = (uint32_t)i; /* a later record replaces an earlier one */
    }
    return 0;
}

const c3d_param *c3d_param_find(const c3d_file *f, const char *group, const char *name)
{
    if (!f || !group || !name)
        return NULL;
    /* A later record of the same name replaces an earlier one (Vicon files repeat whole
     * groups; ezc3d keeps the last as well): the index holds the last. */
    if (!f->pindex)
        return NULL;
    size_t h = param_hash(group, name) & f->pindex_mask;
    while (f->pindex[h] != UINT32_MAX) {
        const c3d_param *p = &f->params[f->pindex[h]];
        if (ascii_ieq(p->name, name) && ascii_ieq(p->group, group))
            return p;
        h = (h + 1) & f->pindex_mask;
    }
    return NULL;
}

int c3d_param_number(const c3d_file *f, const char *group, const char *name, size_t i,
                     double *value)
{
    const c3d_param *p = c3d_param_find(f, group, name);
    if (!p)
        return C3D_E_NOT_FOUND;
    if (p->type == C3D_TYPE_CHAR)
        return C3D_E_TYPE;
    if (i >= p->n_values)
        return C3D_E_NOT_FOUND;
    if (value)
        *value = p->values[i];
    return C3D_OK;
}

int c3d_param_string(const c3d_file *f, const char *group, const char *name, size_t i,
                     const char **value)
{
    const c3d_param *p = c3d_param_find(f, group, name);
    if (!p)
        return C3D_E_NOT_FOUND;
    if (p->type != C3D_TYPE_CHAR)
        return C3D_E_TYPE;
    if (i >= p->n_values)
        return C3D_E_NOT_FOUND;
    if (value)
        *value = p->strings[i];
    return C3D_OK;
}

/* Decodes the values of one parameter record whose data bytes [d, d + size) exist. */
static int param_values(rd *r, c3d_param *p, const uint8_t *d, size_t size)
{
    c3d_file *f = r->f;
    p->raw = arena_alloc(f, size ? size : 1);
    if (!p->raw)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for a parameter");
    if (size)
        memcpy((uint8_t *)p->raw, d, size);
    p->raw_size = size;
    if (p->type == C3D_TYPE_CHAR) {
        /* dims[0] is the string length, the other dimensions count the strings; 0 or 1
         * dimension is one string. */
        size_t len = p->n_dims ? p->dims[0] : 1;
        uint64_t count = 1;
        for (size_t k = 1; k < p->n_dims; k++) {
            count *= p->dims[k];
            if (count > C3D_MAX_EMPTY_STRINGS)
                count = C3D_MAX_EMPTY_STRINGS + 1;
        }
        if (len == 0) {
            /* Zero-length strings take no bytes, so the file does not bound their number:
             * a per-file budget does. */
            if (count > r->empty_budget) {
                warn(r, C3D_W_PARAM, C3D_LOSS, p->offset, "parameter %s declares %llu empty strings; "
                     "%llu kept", p->name, (unsigned long long)count,
                     (unsigned long long)r->empty_budget);
                count = r->empty_budget;
            }
            r->empty_budget -= count;
        }
        const char **s = arena_alloc(f, (count ? count : 1) * sizeof *s);
        if (!s)
            return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for a parameter");
        for (size_t k = 0; k < count; k++) {
            s[k] = len ? arena_str(f, d + k * len, len) : "";
            if (!s[k])
                return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for a parameter");
        }
        p->strings = s;
        p->n_values = count;
        return 0;
    }
    size_t w = (size_t)p->type;
    size_t count = size / w;
    double *v = arena_alloc(f, (count ? count : 1) * sizeof *v);
    if (!v)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for a parameter");
    for (size_t k = 0; k < count; k++) {
        const uint8_t *b = d + k * w;
        switch (p->type) {
        case C3D_TYPE_BYTE: v[k] = (int8_t)b[0]; break;
        case C3D_TYPE_INT: v[k] = get_i16(b, r->proc); break;
        default: v[k] = get_f32(b, r->proc); break;
        }
    }
    p->values = v;
    p->n_values = count;
    return 0;
}

/* Walks the parameter records from byte start; end bounds the section (already clipped to
 * the file).  Records are kept in file order.  A record that cannot be read ends the walk
 * with a warning: what came before it is kept, as a reader of damaged archives must. */
static int parse_params(rd *r, uint64_t start, uint64_t declared_end, uint64_t end)
{
    c3d_file *f = r->f;
    const uint8_t *p = r->p;
    /* Upper bound on the records: each takes at least 4 bytes after the first. */
    uint64_t max_records = (end - start) / 4 + 1;
    if (max_records > C3D_MAX_RECORDS)
        max_records = C3D_MAX_RECORDS;
    size_t cap_g = 16, cap_p = 64;
    c3d_group *groups = malloc(cap_g * sizeof *groups);
    c3d_param *params = malloc(cap_p * sizeof *params);
    size_t ng = 0, np = 0;
    if (!groups || !params) {
        free(groups);
        free(params);
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for the parameter table");
    }
    uint64_t pos = start;
    uint64_t nrec = 0;
    int rc = 0, past_declared = 0;
    for (;;) {
        if (++nrec > max_records) {
            warn(r, C3D_W_PARAM, C3D_LOSS, pos, "more than %u parameter records; the walk ends here",
                 (unsigned)max_records);
            break;
        }
        if (pos + 2 > end) {
            warn(r, C3D_W_PARAM, C3D_NOTE, pos, "parameter section ends without a terminating record");
            break;
        }
        int8_t nlen_s = (int8_t)p[pos];
        int8_t gid = (int8_t)p[pos + 1];
        if (nlen_s == 0)
            break; /* the terminating record */
        size_t nlen = (size_t)(nlen_s < 0 ? -nlen_s : nlen_s);
        uint64_t q = pos + 2;
        if (q + nlen + 2 > end) {
            warn(r, C3D_W_PARAM, C3D_LOSS, pos, "parameter record at %llu runs past the section end",
                 (unsigned long long)pos);
            break;
        }
        const uint8_t *name = p + q;
        q += nlen;
        uint64_t off_pos = q;
        /* The pointer only ever points forward, so it is read unsigned: records longer than
         * 32 KiB (a 255 x 255 CHAR array) need the 16th bit. */
        uint16_t next = get_u16(p + q, r->proc);
        q += 2;
        uint64_t next_pos = next ? off_pos + next : 0;
        if (gid == 0) {
            warn(r, C3D_W_PARAM, C3D_LOSS, pos, "record with group id 0 skipped");
        } else if (gid < 0) {
            if (q + 1 > end) {
                warn(r, C3D_W_PARAM, C3D_LOSS, q, "group record cut short");
                break;
            }
            size_t dlen = p[q];
            q += 1;
            if (q + dlen > end) {
                warn(r, C3D_W_PARAM, C3D_LOSS, q, "group description runs past the section end");
                dlen = (size_t)(end - q);
            }
            if (ng == cap_g) {
                cap_g *= 2;
                void *t = realloc(groups, cap_g * sizeof *groups);
                if (!t) {
                    rc = fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
                    break;
                }
                groups = t;
            }
            c3d_group *g = &groups[ng];
            memset(g, 0, sizeof *g);
            g->id = -gid;
            g->locked = nlen_s < 0;
            g->offset = pos;
            g->name = arena_str(f, name, nlen);
            g->description = arena_str(f, p + q, dlen);
            if (!g->name || !g->description) {
                rc = fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
                break;
            }
            ng++;
        } else {
            if (q + 2 > end) {
                warn(r, C3D_W_PARAM, C3D_LOSS, q, "parameter record cut short");
                break;
            }
            int8_t type = (int8_t)p[q];
            size_t ndims = p[q + 1];
            q += 2;
            if (type != C3D_TYPE_CHAR && type != C3D_TYPE_BYTE && type != C3D_TYPE_INT
                && type != C3D_TYPE_FLOAT) {
                warn(r, C3D_W_PARAM, C3D_LOSS, q - 2, "parameter with invalid type %d skipped", type);
                goto next_record;
            }
            if (q + ndims > end) {
                warn(r, C3D_W_PARAM, C3D_LOSS, q, "parameter dimensions run past the section end");
                break;
            }
            uint64_t count = 1;
            size_t *dims = arena_alloc(f, (ndims ? ndims : 1) * sizeof *dims);
            if (!dims) {
                rc = fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
                break;
            }
            for (size_t k = 0; k < ndims; k++) {
                dims[k] = p[q + k];
                count *= dims[k];
                if (count > end) /* products of bytes overflow nothing below 2^64 here */
                    count = end + 1;
            }
            q += ndims;
            uint64_t size = count * (uint64_t)(type < 0 ? 1 : type);
            if (q + size > end) {
                warn(r, C3D_W_PARAM, C3D_LOSS, q, "data of parameter at %llu runs past the section end",
                     (unsigned long long)pos);
                break;
            }
            uint64_t dq = q;
            q += size;
            size_t dlen = 0;
            if (q + 1 <= end) {
                dlen = p[q];
                q += 1;
                if (q + dlen > end)
                    dlen = (size_t)(end - q);
            }
            if (np == cap_p) {
                cap_p *= 2;
                void *t = realloc(params, cap_p * sizeof *params);
                if (!t) {
                    rc = fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
                    break;
                }
                params = t;
            }
            c3d_param *pp = &params[np];
            memset(pp, 0, sizeof *pp);
            pp->group_id = gid;
            pp->locked = nlen_s < 0;
            pp->type = (c3d_type)type;
            pp->n_dims = ndims;
            pp->dims = ndims ? dims : NULL;
            pp->offset = pos;
            pp->name = arena_str(f, name, nlen);
            pp->description = arena_str(f, p + q, dlen);
            if (!pp->name || !pp->description) {
                rc = fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
                break;
            }
            if ((rc = param_values(r, pp, p + dq, (size_t)size)) != 0)
                break;
            np++;
            if (q > declared_end && !past_declared) {
                past_declared = 1;
                warn(r, C3D_W_PARAM, C3D_NOTE, pos, "parameter %s runs past the %u declared parameter "
                     "blocks (kept: it ends before the data)", pp->name, f->header.n_param_blocks);
            }
        }
    next_record:
        if (next_pos == 0)
            break; /* an offset of 0 marks the last record */
        pos = next_pos; /* > pos: the walk always advances */
    }
    if (rc) {
        free(groups);
        free(params);
        return rc;
    }
    /* Move the tables into the arena so the handle frees them with the rest. */
    f->groups = arena_alloc(f, (ng ? ng : 1) * sizeof *groups);
    f->params = arena_alloc(f, (np ? np : 1) * sizeof *params);
    if (!f->groups || !f->params) {
        free(groups);
        free(params);
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
    }
    if (ng)
        memcpy(f->groups, groups, ng * sizeof *groups);
    if (np)
        memcpy(f->params, params, np * sizeof *params);
    free(groups);
    free(params);
    f->n_groups = ng;
    f->n_params = np;
    /* Resolve group names: the first group record with the id (ids are 1..127). */
    const char *by_id[128] = {0};
    for (size_t k = ng; k-- > 0;)
        by_id[f->groups[k].id & 127] = f->groups[k].name;
    for (size_t i = 0; i < np; i++) {
        const char *g = by_id[f->params[i].group_id & 127];
        f->params[i].group = g ? g : "";
    }
    return build_index(r);
}

/* ---- resolved values --------------------------------------------------------------------- */

/* Reads value i of a numeric parameter; returns 1 when it exists. */
static int pnum(const c3d_file *f, const char *g, const char *n, size_t i, double *v)
{
    const c3d_param *p = c3d_param_find(f, g, n);
    if (!p || p->type == C3D_TYPE_CHAR || i >= p->n_values)
        return 0;
    *v = p->values[i];
    return 1;
}

/* A count: an INT parameter read as unsigned 16 bits (counts may exceed 32767), a FLOAT
 * one truncated to an integer in [0, 2^32 - 1] (NaN is 0), so that every later conversion
 * to an integer type is defined. */
static int pcount(const c3d_file *f, const char *g, const char *n, size_t i, double *v)
{
    const c3d_param *p = c3d_param_find(f, g, n);
    if (!p || p->type == C3D_TYPE_CHAR || i >= p->n_values)
        return 0;
    double x = p->values[i];
    if (p->type == C3D_TYPE_INT && x < 0)
        x += 65536.0;
    else if (p->type == C3D_TYPE_BYTE && x < 0)
        x += 256.0;
    if (!(x >= 0))
        x = 0;
    if (x > 4294967295.0)
        x = 4294967295.0;
    *v = floor(x);
    return 1;
}

/* An int from a parameter value of any type: clamped, NaN is 0. */
static int to_int(double x)
{
    if (!(x == x))
        return 0;
    if (x > 2147483647.0)
        return 2147483647;
    if (x < -2147483647.0)
        return -2147483647;
    return (int)x;
}

/* A float from a double: clamped to the float range (NaN stays NaN). */
static float to_float(double x)
{
    if (x > FLT_MAX)
        return FLT_MAX;
    if (x < -FLT_MAX)
        return -FLT_MAX;
    return (float)x;
}

/* Concatenates the strings of NAME, NAME2, NAME3, ... (the convention for more than 255
 * entries) into out[0..n); entries past what the file holds are "". */
static int gather_strings(rd *r, const char *g, const char *name, const char **out, size_t n)
{
    size_t k = 0;
    for (int part = 1; k < n && part < 1000; part++) {
        char pn[64];
        if (part == 1)
            snprintf(pn, sizeof pn, "%s", name);
        else
            snprintf(pn, sizeof pn, "%s%d", name, part);
        const c3d_param *p = c3d_param_find(r->f, g, pn);
        if (!p)
            break;
        if (p->type != C3D_TYPE_CHAR)
            continue;
        for (size_t i = 0; i < p->n_values && k < n; i++)
            out[k++] = p->strings[i];
    }
    for (; k < n; k++)
        out[k] = "";
    return 0;
}

/* As gather_strings() for numbers; entries past what the file holds get dflt. */
static void gather_numbers(const c3d_file *f, const char *g, const char *name, double *out,
                           size_t n, double dflt, int as_unsigned)
{
    size_t k = 0;
    for (int part = 1; k < n && part < 1000; part++) {
        char pn[64];
        if (part == 1)
            snprintf(pn, sizeof pn, "%s", name);
        else
            snprintf(pn, sizeof pn, "%s%d", name, part);
        const c3d_param *p = c3d_param_find(f, g, pn);
        if (!p)
            break;
        if (p->type == C3D_TYPE_CHAR)
            continue;
        for (size_t i = 0; i < p->n_values && k < n; i++) {
            double x = p->values[i];
            if (as_unsigned && p->type == C3D_TYPE_INT && x < 0)
                x += 65536.0;
            out[k++] = x;
        }
    }
    for (; k < n; k++)
        out[k] = dflt;
}

int c3d_units_to_metres(const char *units, double *factor)
{
    static const struct { const char *name; double m; } table[] = {
        {"mm", 1e-3}, {"cm", 1e-2}, {"m", 1.0}, {"dm", 0.1}, {"km", 1e3},
        {"in", 0.0254}, {"inch", 0.0254}, {"inches", 0.0254}, {"ft", 0.3048},
        {"um", 1e-6}, {"micron", 1e-6}, {"microns", 1e-6},
        {"millimeters", 1e-3}, {"millimetres", 1e-3}, {"meters", 1.0}, {"metres", 1.0},
    };
    if (factor)
        *factor = 0;
    if (!units)
        return C3D_E_NOT_FOUND;
    while (*units == ' ')
        units++;
    char buf[32];
    size_t n = strlen(units);
    while (n > 0 && units[n - 1] == ' ')
        n--;
    if (n == 0 || n >= sizeof buf)
        return C3D_E_NOT_FOUND;
    memcpy(buf, units, n);
    buf[n] = 0;
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (ascii_ieq(buf, table[i].name)) {
            if (factor)
                *factor = table[i].m;
            return C3D_OK;
        }
    return C3D_E_NOT_FOUND;
}

static int str_ieq_prefix(const char *s, const char *word)
{
    size_t n = strlen(word);
    for (size_t i = 0; i < n; i++) {
        unsigned char a = (unsigned char)s[i], b = (unsigned char)word[i];
        if (a >= 'a' && a <= 'z')
            a = (unsigned char)(a - 32);
        if (a != b)
            return 0;
    }
    return 1;
}

/* Points: labels, subjects, descriptions and kinds. */
static int build_points(rd *r)
{
    c3d_file *f = r->f;
    size_t n = f->info.n_points;
    if (!n)
        return 0;
    const char **labels = arena_alloc(f, n * sizeof *labels);
    const char **descr = arena_alloc(f, n * sizeof *descr);
    f->points = arena_alloc(f, n * sizeof *f->points);
    if (!labels || !descr || !f->points)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for point labels");
    gather_strings(r, "POINT", "LABELS", labels, n);
    gather_strings(r, "POINT", "DESCRIPTIONS", descr, n);
    static const struct { const char *param; c3d_point_kind kind; } kinds[] = {
        {"ANGLES", C3D_POINT_ANGLE}, {"FORCES", C3D_POINT_FORCE},
        {"MOMENTS", C3D_POINT_MOMENT}, {"POWERS", C3D_POINT_POWER},
        {"SCALARS", C3D_POINT_SCALAR}, {"REACTIONS", C3D_POINT_REACTION},
    };
    size_t missing = 0;
    for (size_t i = 0; i < n; i++) {
        c3d_point *pt = &f->points[i];
        pt->label = labels[i];
        pt->description = descr[i];
        pt->kind = C3D_POINT_MARKER;
        if (!*labels[i])
            missing++;
        const char *colon = strchr(labels[i], ':');
        if (colon) {
            size_t sl = (size_t)(colon - labels[i]);
            pt->subject = arena_str(f, (const uint8_t *)labels[i], sl);
            if (!pt->subject)
                return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for point labels");
            pt->name = colon + 1;
        } else {
            pt->subject = "";
            pt->name = labels[i];
        }
    }
    if (missing)
        warn(r, C3D_W_POINTS, C3D_LOSS, C3D_NO_OFFSET, "%zu of %zu points have no label", missing, n);
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        for (int part = 1; part < 1000; part++) {
            char pn[32];
            if (part == 1)
                snprintf(pn, sizeof pn, "%s", kinds[k].param);
            else
                snprintf(pn, sizeof pn, "%s%d", kinds[k].param, part);
            const c3d_param *p = c3d_param_find(f, "POINT", pn);
            if (!p)
                break;
            if (p->type != C3D_TYPE_CHAR)
                continue;
            for (size_t s = 0; s < p->n_values; s++) {
                const char *want = p->strings[s];
                if (!*want)
                    continue;
                for (size_t i = 0; i < n; i++)
                    if (f->points[i].kind == C3D_POINT_MARKER
                        && (strcmp(f->points[i].label, want) == 0
                            || strcmp(f->points[i].name, want) == 0))
                        f->points[i].kind = kinds[k].kind;
            }
        }
    }
    return 0;
}

static int build_analog(rd *r)
{
    c3d_file *f = r->f;
    size_t n = f->info.n_analog;
    if (!n)
        return 0;
    const char **labels = arena_alloc(f, n * sizeof *labels);
    const char **descr = arena_alloc(f, n * sizeof *descr);
    const char **units = arena_alloc(f, n * sizeof *units);
    double *scale = malloc(n * sizeof *scale);
    double *offset = malloc(n * sizeof *offset);
    f->channels = arena_alloc(f, n * sizeof *f->channels);
    if (!labels || !descr || !units || !scale || !offset || !f->channels) {
        free(scale);
        free(offset);
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for analog channels");
    }
    gather_strings(r, "ANALOG", "LABELS", labels, n);
    gather_strings(r, "ANALOG", "DESCRIPTIONS", descr, n);
    gather_strings(r, "ANALOG", "UNITS", units, n);
    gather_numbers(f, "ANALOG", "SCALE", scale, n, 1.0, 0);
    gather_numbers(f, "ANALOG", "OFFSET", offset, n, 0.0, f->info.analog_unsigned);
    for (size_t i = 0; i < n; i++) {
        f->channels[i].label = labels[i];
        f->channels[i].description = descr[i];
        f->channels[i].units = units[i];
        f->channels[i].scale = scale[i];
        f->channels[i].offset = offset[i];
    }
    free(scale);
    free(offset);
    return 0;
}

/* Events from the header block (words 150-234) and the EVENT group. */
static int build_events(rd *r)
{
    c3d_file *f = r->f;
    const uint8_t *h = r->p;
    size_t nh = 0;
    if (f->header.n_events > 0 && (f->header.has_4char_events || f->header.n_events <= 18)) {
        nh = f->header.n_events;
        if (nh > 18) {
            warn(r, C3D_W_EVENTS, C3D_NOTE, 300, "header declares %zu events, at most 18 are stored", nh);
            nh = 18;
        }
    }
    size_t ng = 0;
    /* BKIN Dexterit-E names the group EVENTS; the parameters are the same. */
    const char *eg = "EVENT";
    const c3d_param *lab = c3d_param_find(f, eg, "LABELS");
    if (!lab && c3d_param_find(f, "EVENTS", "LABELS")) {
        eg = "EVENTS";
        lab = c3d_param_find(f, eg, "LABELS");
    }
    const c3d_param *tim = c3d_param_find(f, eg, "TIMES");
    double used = 0;
    if (lab && lab->type == C3D_TYPE_CHAR) {
        ng = lab->n_values;
        if (pcount(f, eg, "USED", 0, &used)) {
            if ((size_t)used < ng)
                ng = (size_t)used;
            else if ((size_t)used > ng)
                warn(r, C3D_W_EVENTS, C3D_LOSS, lab->offset, "%s:USED %.0f exceeds the %zu labels", eg,
                     used, ng);
        }
    }
    f->events = arena_alloc(f, (nh + ng ? nh + ng : 1) * sizeof *f->events);
    if (!f->events)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for events");
    size_t k = 0;
    for (size_t i = 0; i < nh; i++, k++) {
        c3d_event *e = &f->events[k];
        e->time = get_f32(h + 304 + 4 * i, r->proc);
        e->display = h[376 + i];
        e->label = arena_str(f, h + 396 + 4 * i, 4);
        if (!e->label)
            return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for events");
        e->context = e->description = e->subject = "";
        e->source = C3D_EVENT_HEADER;
    }
    if (ng) {
        const char **ctx = arena_alloc(f, ng * sizeof *ctx);
        const char **des = arena_alloc(f, ng * sizeof *des);
        const char **sub = arena_alloc(f, ng * sizeof *sub);
        if (!ctx || !des || !sub)
            return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for events");
        gather_strings(r, eg, "CONTEXTS", ctx, ng);
        gather_strings(r, eg, "DESCRIPTIONS", des, ng);
        gather_strings(r, eg, "SUBJECTS", sub, ng);
        int short_times = !tim || tim->type == C3D_TYPE_CHAR || tim->n_values < 2 * ng;
        if (short_times)
            warn(r, C3D_W_EVENTS, C3D_LOSS, tim ? tim->offset : C3D_NO_OFFSET,
                 "%s:TIMES holds fewer than 2 x %zu values", eg, ng);
        for (size_t i = 0; i < ng; i++, k++) {
            c3d_event *e = &f->events[k];
            e->label = lab->strings[i];
            e->context = ctx[i];
            e->description = des[i];
            e->subject = sub[i];
            double mins = 0, secs = 0, icon = 0;
            if (tim && tim->type != C3D_TYPE_CHAR && 2 * i + 1 < tim->n_values) {
                mins = tim->values[2 * i];
                secs = tim->values[2 * i + 1];
            }
            e->time = 60.0 * mins + secs;
            if (pnum(f, eg, "ICON_IDS", i, &icon))
                e->display = to_int(icon);
            e->source = C3D_EVENT_GROUP;
        }
    }
    f->n_events = k;
    return 0;
}

static int build_force_plates(rd *r)
{
    c3d_file *f = r->f;
    double used = 0;
    if (!pcount(f, "FORCE_PLATFORM", "USED", 0, &used) || used < 1)
        return 0;
    const c3d_param *ch = c3d_param_find(f, "FORCE_PLATFORM", "CHANNEL");
    const c3d_param *co = c3d_param_find(f, "FORCE_PLATFORM", "CORNERS");
    const c3d_param *orr = c3d_param_find(f, "FORCE_PLATFORM", "ORIGIN");
    const c3d_param *cal = c3d_param_find(f, "FORCE_PLATFORM", "CAL_MATRIX");
    size_t n = (size_t)used;
    /* More plates than the TYPE list is a contradiction; the list bounds it (and so the
     * allocation is bounded by the parameter bytes). */
    const c3d_param *ty = c3d_param_find(f, "FORCE_PLATFORM", "TYPE");
    size_t ntypes = ty && ty->type != C3D_TYPE_CHAR ? ty->n_values : 0;
    if (n > ntypes) {
        warn(r, C3D_W_FORCE_PLATE, C3D_LOSS, ty ? ty->offset : C3D_NO_OFFSET,
             "FORCE_PLATFORM:USED %zu but %zu TYPE entries; %zu plates kept", n, ntypes, ntypes);
        n = ntypes;
    }
    if (!n)
        return 0;
    f->plates = arena_alloc(f, n * sizeof *f->plates);
    if (!f->plates)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for force plates");
    size_t chrows = 0;
    if (ch && ch->type != C3D_TYPE_CHAR && ch->n_values)
        chrows = ch->n_dims >= 2 ? ch->dims[0] : ch->n_values / n;
    for (size_t i = 0; i < n; i++) {
        c3d_force_plate *fp = &f->plates[i];
        fp->type = to_int(ty->values[i]);
        size_t want = fp->type == 3 ? 8 : fp->type == 5 ? 8 : fp->type == 6 ? 12 : 6;
        size_t have = chrows;
        if (have > C3D_FP_MAX_CHANNELS)
            have = C3D_FP_MAX_CHANNELS;
        fp->n_channels = have < want ? have : want;
        if (chrows && (i + 1) * chrows <= ch->n_values) {
            for (size_t c = 0; c < fp->n_channels; c++)
                fp->channel[c] = to_int(ch->values[i * chrows + c]);
        } else {
            fp->n_channels = 0;
            warn(r, C3D_W_FORCE_PLATE, C3D_LOSS, ch ? ch->offset : C3D_NO_OFFSET,
                 "FORCE_PLATFORM:CHANNEL has no column for plate %zu", i + 1);
        }
        if (co && co->type != C3D_TYPE_CHAR && (i + 1) * 12 <= co->n_values)
            for (size_t c = 0; c < 4; c++)
                for (size_t a = 0; a < 3; a++)
                    fp->corners[c][a] = co->values[i * 12 + c * 3 + a];
        if (orr && orr->type != C3D_TYPE_CHAR && (i + 1) * 3 <= orr->n_values)
            for (size_t a = 0; a < 3; a++)
                fp->origin[a] = orr->values[i * 3 + a];
        if (cal && cal->type != C3D_TYPE_CHAR && cal->n_dims >= 2) {
            size_t rows = cal->dims[0], cols = cal->dims[1];
            if (rows && cols && rows <= C3D_FP_MAX_CHANNELS && cols <= C3D_FP_MAX_CHANNELS
                && (i + 1) * rows * cols <= cal->n_values) {
                fp->has_cal_matrix = 1;
                fp->cal_rows = rows;
                fp->cal_cols = cols;
                /* Stored column-major (first dimension fastest): element (row, col) is at
                 * row + col * rows. */
                for (size_t a = 0; a < rows; a++)
                    for (size_t b = 0; b < cols; b++)
                        fp->cal_matrix[a * cols + b] = cal->values[i * rows * cols + b * rows + a];
            }
        }
    }
    f->n_plates = n;
    return 0;
}

/* ---- data -------------------------------------------------------------------------------- */

/* Decodes the points of nframes frames, each frame_bytes long, starting at d. */
#define DECODE_POINTS_INT(GET16)                                                             \
    for (size_t fr = 0; fr < nframes; fr++) {                                                \
        const uint8_t *b = d + fr * frame_bytes;                                             \
        size_t s0 = fr * np;                                                                 \
        for (size_t i = 0; i < np; i++, b += 8) {                                            \
            size_t s = s0 + i;                                                               \
            float x = (float)(int16_t)GET16(b) * sc, y = (float)(int16_t)GET16(b + 2) * sc;  \
            float z = (float)(int16_t)GET16(b + 4) * sc;                                     \
            int w = (int16_t)GET16(b + 6);                                                   \
            xyz[3 * s] = x; xyz[3 * s + 1] = y; xyz[3 * s + 2] = z;                          \
            fourth[s] = (float)w;                                                            \
            uint8_t fl = 0;                                                                  \
            if (w < 0) {                                                                     \
                res[s] = -1.0f; cam[s] = 0; fl = C3D_SAMPLE_NEG_RESIDUAL;                    \
            } else {                                                                         \
                res[s] = (float)(w & 0xff) * asc; cam[s] = (uint8_t)(w >> 8);                \
                fl = C3D_SAMPLE_VALID;                                                       \
            }                                                                                \
            if (x == 0.0f && y == 0.0f && z == 0.0f) fl |= C3D_SAMPLE_ZERO_XYZ;              \
            flg[s] = fl;                                                                     \
        }                                                                                    \
    }

#define DECODE_POINTS_FLOAT(GETF)                                                            \
    for (size_t fr = 0; fr < nframes; fr++) {                                                \
        const uint8_t *b = d + fr * frame_bytes;                                             \
        size_t s0 = fr * np;                                                                 \
        for (size_t i = 0; i < np; i++, b += 16) {                                           \
            size_t s = s0 + i;                                                               \
            float x = GETF(b), y = GETF(b + 4), z = GETF(b + 8), v = GETF(b + 12);           \
            xyz[3 * s] = x; xyz[3 * s + 1] = y; xyz[3 * s + 2] = z;                          \
            fourth[s] = v;                                                                   \
            uint8_t fl = 0;                                                                  \
            if (!(v >= 0.0f)) {                                                              \
                res[s] = -1.0f; cam[s] = 0; fl = C3D_SAMPLE_NEG_RESIDUAL;                    \
            } else {                                                                         \
                /* Converted to an integer, the value gives two bytes; values beyond 16   \
                 * bits (garbage some writers leave) are clamped to 0xFFFF. */               \
                uint32_t w = v < 65536.0f ? (uint32_t)v : 0xffffu;                           \
                res[s] = (float)(w & 0xffu) * asc; cam[s] = (uint8_t)(w >> 8);               \
                fl = C3D_SAMPLE_VALID;                                                       \
            }                                                                                \
            if (!isfinite(x) || !isfinite(y) || !isfinite(z)) {                              \
                fl = (uint8_t)((fl & ~C3D_SAMPLE_VALID) | C3D_SAMPLE_NAN);                   \
            } else if (x == 0.0f && y == 0.0f && z == 0.0f) fl |= C3D_SAMPLE_ZERO_XYZ;       \
            flg[s] = fl;                                                                     \
        }                                                                                    \
    }

#define DECODE_ANALOG(GETV)                                                                  \
    for (size_t fr = 0; fr < nframes; fr++) {                                                \
        const uint8_t *b = d + fr * frame_bytes + point_bytes;                               \
        float *raw = araw + fr * per_frame;                                                  \
        float *out = ascaled + fr * per_frame;                                               \
        for (size_t k = 0; k < ns; k++)                                                      \
            for (size_t c = 0; c < na; c++, b += vw) {                                       \
                float v = GETV(b);                                                           \
                *raw++ = v;                                                                  \
                *out++ = (v - off[c]) * mul[c];                                              \
            }                                                                                \
    }

#define LE16(b) ((uint16_t)((unsigned)(b)[1] << 8 | (b)[0]))
#define BE16(b) ((uint16_t)((unsigned)(b)[0] << 8 | (b)[1]))
#define S16LE(b) ((float)(int16_t)LE16(b))
#define S16BE(b) ((float)(int16_t)BE16(b))
#define U16LE(b) ((float)LE16(b))
#define U16BE(b) ((float)BE16(b))

/* Bytes of one frame (points then analog) in the handle's layout. */
static size_t frame_size(const c3d_info *in)
{
    size_t vw = in->is_float ? 4 : 2;
    return (in->n_points * 4 + in->n_analog * in->analog_samples) * vw;
}

/* Decodes nframes frames starting at d into the arrays (each sized for nframes): points into
 * xyz, res, cam, flg, fourth (when the file has points), analog into araw, ascaled (when it
 * has channels).  Returns 0 or C3D_E_NOMEM. */
static int decode_frames(const c3d_file *f, const uint8_t *d, size_t nframes, float *xyz, float *res,
                         uint8_t *cam, uint8_t *flg, float *fourth, float *araw, float *ascaled)
{
    const c3d_info *in = &f->info;
    c3d_processor proc = in->processor;
    size_t np = in->n_points, na = in->n_analog, ns = in->analog_samples;
    size_t vw = in->is_float ? 4 : 2;
    size_t point_bytes = np * 4 * vw;
    size_t per_frame = na * ns;
    size_t frame_bytes = frame_size(in);
    if (nframes && np) {
        float sc = to_float(in->point_scale);
        float asc = to_float(fabs(in->point_scale));
        if (!in->is_float) {
            if (proc == C3D_PROC_MIPS) {
                DECODE_POINTS_INT(BE16)
            } else {
                DECODE_POINTS_INT(LE16)
            }
        } else if (proc == C3D_PROC_DEC) {
            DECODE_POINTS_FLOAT(float_dec)
        } else if (proc == C3D_PROC_MIPS) {
            DECODE_POINTS_FLOAT(float_be)
        } else {
            DECODE_POINTS_FLOAT(float_le)
        }
    }
    if (nframes && per_frame) {
        float *off = malloc(na * sizeof(float));
        float *mul = malloc(na * sizeof(float));
        if (!off || !mul) {
            free(off);
            free(mul);
            return C3D_E_NOMEM;
        }
        for (size_t c = 0; c < na; c++) {
            off[c] = to_float(f->channels[c].offset);
            mul[c] = to_float(f->channels[c].scale * in->analog_gen_scale);
        }
        if (in->is_float) {
            if (proc == C3D_PROC_DEC) {
                DECODE_ANALOG(float_dec)
            } else if (proc == C3D_PROC_MIPS) {
                DECODE_ANALOG(float_be)
            } else {
                DECODE_ANALOG(float_le)
            }
        } else if (in->analog_unsigned) {
            if (proc == C3D_PROC_MIPS) {
                DECODE_ANALOG(U16BE)
            } else {
                DECODE_ANALOG(U16LE)
            }
        } else {
            if (proc == C3D_PROC_MIPS) {
                DECODE_ANALOG(S16BE)
            } else {
                DECODE_ANALOG(S16LE)
            }
        }
        free(off);
        free(mul);
    }
    return 0;
}

static int decode_data(rd *r, uint64_t data_off, size_t nframes)
{
    c3d_file *f = r->f;
    const c3d_info *in = &f->info;
    size_t np = in->n_points, na = in->n_analog, ns = in->analog_samples;
    size_t nsamp = nframes * np;
    size_t nval = nframes * na * ns;
    f->analog_samples_total = nframes * ns;
    if (nsamp) {
        f->xyz = malloc(nsamp * 3 * sizeof(float));
        f->residual = malloc(nsamp * sizeof(float));
        f->fourth = malloc(nsamp * sizeof(float));
        f->cameras = malloc(nsamp);
        f->flags = malloc(nsamp);
        if (!f->xyz || !f->residual || !f->fourth || !f->cameras || !f->flags)
            return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for %zu point samples",
                        nsamp);
    }
    if (nval) {
        f->analog_raw = malloc(nval * sizeof(float));
        f->analog_scaled = malloc(nval * sizeof(float));
        if (!f->analog_raw || !f->analog_scaled)
            return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for %zu analog values",
                        nval);
    }
    if (decode_frames(f, r->p + data_off, nframes, f->xyz, f->residual, f->cameras, f->flags,
                      f->fourth, f->analog_raw, f->analog_scaled))
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for %zu analog channels", na);
    return 0;
}

int c3d_decode_frames(const c3d_file *f, const void *data, size_t size, size_t first,
                      size_t count, const c3d_frames_out *out)
{
    if (!f || !out || (!data && size))
        return C3D_E_ARG;
    const c3d_info *in = &f->info;
    if (first > in->n_frames || count > in->n_frames - first)
        return C3D_E_ARG;
    /* The bytes must hold every frame the handle decoded from them at open. */
    if (in->data_offset > size || in->data_bytes > size - in->data_offset)
        return C3D_E_ARG;
    if (count == 0)
        return C3D_OK;
    if (in->n_points && (!out->xyz || !out->residual || !out->cameras || !out->flags || !out->fourth))
        return C3D_E_ARG;
    if (in->n_analog && in->analog_samples && (!out->analog_raw || !out->analog_scaled))
        return C3D_E_ARG;
    const uint8_t *d = (const uint8_t *)data + in->data_offset + first * frame_size(in);
    return decode_frames(f, d, count, out->xyz, out->residual, out->cameras, out->flags,
                         out->fourth, out->analog_raw, out->analog_scaled);
}

/* ---- rotations ------------------------------------------------------------------------------ */

/* The ROTATION group and its data section (c3d.h, "rotations"). */
static int build_rotations(rd *r)
{
    c3d_file *f = r->f;
    c3d_rotation_info *ri = &f->rot;
    double v;
    if (!pcount(f, "ROTATION", "USED", 0, &v) || v < 1)
        return 0;
    if (v > C3D_MAX_POINTS)
        return fail(r, C3D_E_LIMIT, c3d_param_find(f, "ROTATION", "USED")->offset,
                    "ROTATION:USED %.0f exceeds %u", v, C3D_MAX_POINTS);
    size_t nr = (size_t)v;
    /* The ratio is checked as a double before it becomes a count: a RATE far above the point
     * rate gives a quotient no size_t holds (found by make fuzz-long). */
    double ratio_d = 1;
    if (pcount(f, "ROTATION", "RATIO", 0, &v) && v >= 1)
        ratio_d = v;
    else if (pnum(f, "ROTATION", "RATE", 0, &v) && f->info.point_rate > 0 && v > 0)
        ratio_d = fmax(1.0, floor(v / f->info.point_rate + 0.5));
    if (!(ratio_d <= C3D_MAX_ROTATION_RATIO))
        return fail(r, C3D_E_LIMIT, c3d_param_find(f, "ROTATION", "USED")->offset,
                    "ROTATION ratio %.0f exceeds %u subframes", ratio_d, C3D_MAX_ROTATION_RATIO);
    size_t ratio = (size_t)ratio_d;
    const c3d_header *h = &f->header;
    uint64_t param_end_block = (uint64_t)h->param_block + (h->n_param_blocks ? h->n_param_blocks : 1);
    const c3d_param *ds = c3d_param_find(f, "ROTATION", "DATA_START");
    if (!pcount(f, "ROTATION", "DATA_START", 0, &v) || v < (double)param_end_block)
        return fail(r, C3D_E_MALFORMED, ds ? ds->offset : C3D_NO_OFFSET,
                    "ROTATION:USED is %zu but ROTATION:DATA_START %s", nr,
                    ds ? "points inside the header or parameter blocks" : "is missing");
    ri->n_rotations = nr;
    ri->ratio = ratio;
    ri->rate = f->info.point_rate * (double)ratio;
    ri->data_offset = ((uint64_t)v - 1) * C3D_BLOCK;
    f->rot_labels = arena_alloc(f, nr * sizeof *f->rot_labels);
    if (!f->rot_labels)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
    gather_strings(r, "ROTATION", "LABELS", f->rot_labels, nr);
    if (f->flags_open & C3D_OPEN_METADATA_ONLY)
        return 0;
    size_t nf = f->info.n_frames;
    uint64_t per_frame = (uint64_t)ratio * nr * C3D_ROTATION_FLOATS * 4;
    if ((uint64_t)nf > C3D_MAX_FILE_BYTES / per_frame)
        return fail(r, C3D_E_LIMIT, ri->data_offset, "rotation data section too large");
    uint64_t want = (uint64_t)nf * per_frame;
    if (want > C3D_MAX_FILE_BYTES)
        return fail(r, C3D_E_LIMIT, ri->data_offset, "rotation data section too large");
    if (want == 0)
        return 0;
    uint64_t have = ri->data_offset < r->n ? r->n - ri->data_offset : 0;
    size_t complete = (size_t)(have / per_frame < nf ? have / per_frame : nf);
    /* ROTATION:FRAMES (Visual3D's description of the type) may say the section is shorter. */
    if (pcount(f, "ROTATION", "FRAMES", 0, &v) && v >= 1 && v < (double)complete) {
        warn(r, C3D_W_FRAMES, C3D_NOTE, c3d_param_find(f, "ROTATION", "FRAMES")->offset,
             "ROTATION:FRAMES %.0f is less than the %zu point frames; the rest have no pose", v, nf);
        complete = (size_t)v;
    } else if (complete < nf) {
        warn(r, C3D_W_FRAMES, C3D_LOSS, r->n, "rotation data holds %zu complete frames of %zu; the rest are missing",
             complete, nf);
    }
    /* The frames without a pose are filled in (NaN, reliability -1): bytes the file does not
     * hold.  More of them than the file's own size (a few bytes declaring 65,535 frames of a
     * thousand segments asked for gigabytes) leave the poses out instead, so that what is
     * allocated stays bounded by the file. */
    if ((uint64_t)(nf - complete) * per_frame > r->n) {
        warn(r, C3D_W_FRAMES, C3D_LOSS, ri->data_offset, "rotation data holds %zu of %zu frames; the %zu without a "
             "pose would take %llu bytes, more than the file's %llu: the poses are left out",
             complete, nf, nf - complete, (unsigned long long)((uint64_t)(nf - complete) * per_frame),
             (unsigned long long)r->n);
        ri->n_rotations = 0;
        return 0;
    }
    size_t nval = (size_t)(want / 4);
    f->rotations = malloc(nval * sizeof(float));
    if (!f->rotations)
        return fail(r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory for %zu rotation values", nval);
    size_t nread = complete * (size_t)(per_frame / 4);
    if (r->src) {
        /* Read into the array itself and convert each word where it lies (a float is as
         * long as the word it comes from). */
        int rc = nread ? r->src->read(r->src->ctx, ri->data_offset, f->rotations, nread * 4, r->err) : 0;
        if (rc) {
            r->status = rc;
            return rc;
        }
        unsigned char *w = (unsigned char *)f->rotations;
        for (size_t k = 0; k < nread; k++)
            f->rotations[k] = get_f32(w + 4 * k, r->proc);
    } else {
        const uint8_t *d = r->p + ri->data_offset;
        for (size_t k = 0; k < nread; k++)
            f->rotations[k] = get_f32(d + 4 * k, r->proc);
    }
    for (size_t k = nread; k < nval; k++)
        f->rotations[k] = (k % C3D_ROTATION_FLOATS == C3D_ROTATION_FLOATS - 1) ? -1.0f : NAN;
    return 0;
}

/* ---- open --------------------------------------------------------------------------------- */

static int is_upper_ascii(const char *s, const char *word)
{
    return str_ieq_prefix(s, word) && s[strlen(word)] == 0;
}

/* Applies the rules of c3d.h to header and parameters, fills f->info, and decodes data. */
static int resolve_and_decode(rd *r, uint64_t param_off)
{
    c3d_file *f = r->f;
    c3d_header *h = &f->header;
    c3d_info *in = &f->info;
    double v;

    in->processor = r->proc;

    /* Storage and scale. */
    double scale = h->scale;
    if (pnum(f, "POINT", "SCALE", 0, &v)) {
        if ((v < 0) != (h->scale < 0) && h->scale != 0)
            warn(r, C3D_W_SCALE, C3D_NOTE, 12, "header scale %g and POINT:SCALE %g disagree on storage; "
                 "the parameter is used", (double)h->scale, v);
        scale = v;
    }
    if (!isfinite(scale))
        return fail(r, C3D_E_MALFORMED, 12, "point scale factor is not a finite number");
    in->point_scale = scale;
    in->is_float = scale < 0;

    /* Data start. */
    uint64_t param_end_block =
        (uint64_t)h->param_block + (h->n_param_blocks ? h->n_param_blocks : 1);
    uint64_t data_block = h->data_start;
    if (pcount(f, "POINT", "DATA_START", 0, &v) && (uint64_t)v != data_block) {
        if (data_block == 0 || data_block < param_end_block) {
            if (v >= 1) {
                warn(r, C3D_W_DATA_START, C3D_NOTE, 16, "header data start %u replaced by "
                     "POINT:DATA_START %.0f", h->data_start, v);
                data_block = (uint64_t)v;
            }
        } else {
            warn(r, C3D_W_DATA_START, C3D_NOTE, 16, "header data start %u and POINT:DATA_START %.0f "
                 "disagree; the header is used", h->data_start, v);
        }
    }
    if (data_block == 0)
        return fail(r, C3D_E_MALFORMED, 16, "data start block is 0");
    uint64_t data_off = (data_block - 1) * C3D_BLOCK;
    if (data_off < param_off + 4)
        return fail(r, C3D_E_MALFORMED, 16, "data start block %llu lies before the parameter "
                    "section", (unsigned long long)data_block);
    in->data_offset = data_off;

    /* Points. */
    size_t np = h->n_points;
    if (pcount(f, "POINT", "USED", 0, &v) && (size_t)v != np) {
        warn(r, C3D_W_POINTS, C3D_NOTE, 2, "header has %u points, POINT:USED %.0f; the parameter is used",
             h->n_points, v);
        np = (size_t)v;
    }
    if (np > C3D_MAX_POINTS)
        return fail(r, C3D_E_LIMIT, 2, "%zu points exceed the cap of %u", np, C3D_MAX_POINTS);
    in->n_points = np;

    /* Analog. */
    const c3d_param *fmt = c3d_param_find(f, "ANALOG", "FORMAT");
    in->analog_unsigned = fmt && fmt->type == C3D_TYPE_CHAR && fmt->n_values >= 1
                          && is_upper_ascii(fmt->strings[0], "UNSIGNED") && !in->is_float;
    /* Two readings of the analog layout: the parameters' (ANALOG:USED channels x header
     * word 10 samples) and the header's (word 3 values per frame in word 10 samples).
     * They usually agree; when not, the data's size decides (below). */
    size_t ns_hdr = h->analog_samples;
    size_t na_par = 0, ns_par = ns_hdr;
    int have_used = pcount(f, "ANALOG", "USED", 0, &v);
    if (have_used) {
        na_par = (size_t)v;
        if (ns_par == 0 && na_par > 0 && h->analog_per_frame && h->analog_per_frame % na_par == 0)
            ns_par = h->analog_per_frame / na_par;
    }
    size_t na_hdr = ns_hdr ? h->analog_per_frame / ns_hdr : 0;
    int hdr_ok = ns_hdr ? h->analog_per_frame % ns_hdr == 0 : h->analog_per_frame == 0;
    size_t na = have_used ? na_par : na_hdr;
    size_t ns = have_used ? ns_par : ns_hdr;
    in->analog_gen_scale = 1.0;
    if (pnum(f, "ANALOG", "GEN_SCALE", 0, &v))
        in->analog_gen_scale = v;

    /* Rates. */
    in->point_rate = h->frame_rate;
    int have_prate = pnum(f, "POINT", "RATE", 0, &v);
    if (have_prate && v > 0 && isfinite(v)) {
        if (fabs(v - h->frame_rate) > 1e-3 * fabs(v))
            warn(r, C3D_W_RATE, C3D_NOTE, 20, "header frame rate %g and POINT:RATE %g disagree; the "
                 "parameter is used", (double)h->frame_rate, v);
        in->point_rate = v;
    } else if (have_prate) {
        warn(r, C3D_W_RATE, C3D_NOTE, 20, "POINT:RATE %g is not a rate; the header frame rate %g "
             "is used", v, (double)h->frame_rate);
    }
    if (!isfinite(in->point_rate) || in->point_rate <= 0) {
        if (!have_prate || (v > 0 && isfinite(v)))
            warn(r, C3D_W_RATE, C3D_NOTE, 20, "header frame rate %g is not a rate and POINT:RATE "
                 "is absent; the point rate is 0", (double)h->frame_rate);
        in->point_rate = 0;
    }

    /* Units. */
    in->point_units = "mm";
    const char *u;
    if (c3d_param_string(f, "POINT", "UNITS", 0, &u) == 0 && *u)
        in->point_units = u;
    if (c3d_units_to_metres(in->point_units, &in->units_to_metres) != 0)
        in->units_to_metres = 0;

    /* Frames. */
    uint64_t first = h->first_frame, last = h->last_frame;
    double ts = 0, te = 0;
    const c3d_param *as = c3d_param_find(f, "TRIAL", "ACTUAL_START_FIELD");
    const c3d_param *ae = c3d_param_find(f, "TRIAL", "ACTUAL_END_FIELD");
    int have_trial = 0;
    if (as && ae && as->type == C3D_TYPE_INT && ae->type == C3D_TYPE_INT && as->n_values >= 2
        && ae->n_values >= 2) {
        ts = (double)((uint32_t)(uint16_t)(int16_t)as->values[0]
                      | (uint32_t)(uint16_t)(int16_t)as->values[1] << 16);
        te = (double)((uint32_t)(uint16_t)(int16_t)ae->values[0]
                      | (uint32_t)(uint16_t)(int16_t)ae->values[1] << 16);
        have_trial = te >= ts && ts >= 1;
    }
    if (have_trial && (last == 0xFFFF || te - ts > (double)last - (double)first)) {
        first = (uint64_t)ts;
        last = (uint64_t)te;
    }
    uint64_t header_frames = last >= first ? last - first + 1 : 0;
    if (h->first_frame == 0 && h->last_frame == 0)
        header_frames = 0;
    in->first_frame = (uint32_t)(first > UINT32_MAX ? UINT32_MAX : first);

    uint64_t vw = in->is_float ? 4 : 2;
    uint64_t avail = r->n > data_off ? r->n - data_off : 0;
    uint64_t nframes = header_frames;
    double pfv = 0;
    if (pcount(f, "POINT", "FRAMES", 0, &pfv) && pfv >= 1 && isfinite(pfv) && pfv < 1e12)
        nframes = (uint64_t)pfv;
    int analog_warned = 0;
    if (have_used && hdr_ok && na_hdr * ns_hdr != na_par * ns_par) {
        uint64_t fb_par = ((uint64_t)np * 4 + (uint64_t)na_par * ns_par) * vw;
        uint64_t fb_hdr = ((uint64_t)np * 4 + (uint64_t)na_hdr * ns_hdr) * vw;
        /* Products are compared by division: counts from a damaged file may be huge. */
        int par_fits = nframes == 0 || fb_par <= avail / nframes;
        int hdr_fits = nframes == 0 || fb_hdr <= avail / nframes;
        int use_hdr = hdr_fits && (!par_fits || fb_hdr > fb_par);
        analog_warned = 1;
        warn(r, C3D_W_ANALOG, C3D_NOTE, 4, "header has %u analog values per frame, ANALOG:USED %zu x %zu "
             "samples; the %s, which the data size fits better, is used", h->analog_per_frame,
             na_par, ns_par, use_hdr ? "header" : "parameter");
        if (use_hdr) {
            na = na_hdr;
            ns = ns_hdr;
        }
    } else if (!hdr_ok && !have_used) {
        analog_warned = 1;
        warn(r, C3D_W_ANALOG, C3D_NOTE, 4, "header analog values per frame %u not a multiple of %zu",
             h->analog_per_frame, ns_hdr);
    }
    if (na == 0)
        ns = 0;
    if (ns == 0)
        na = 0;
    if (na > C3D_MAX_ANALOG)
        return fail(r, C3D_E_LIMIT, 4, "%zu analog channels exceed the cap of %u", na,
                    C3D_MAX_ANALOG);
    in->n_analog = na;
    in->analog_samples = ns;
    in->analog_rate = in->point_rate * (double)ns;
    if (pnum(f, "ANALOG", "RATE", 0, &v)) {
        if (v > 0 && isfinite(v)) {
            if (ns && fabs(v - in->analog_rate) > 1e-3 * v)
                warn(r, C3D_W_RATE, C3D_NOTE, C3D_NO_OFFSET, "ANALOG:RATE %g differs from point "
                     "rate x %zu", v, ns);
            in->analog_rate = v;
        } else if (na || !(v == 0)) {
            /* 0 without analog channels is how writers leave the group unused. */
            warn(r, C3D_W_RATE, C3D_NOTE, C3D_NO_OFFSET, "ANALOG:RATE %g is not a rate; point "
                 "rate x %zu samples = %g Hz is used", v, ns, in->analog_rate);
        }
    }
    if (!analog_warned && (uint64_t)na * ns != h->analog_per_frame)
        warn(r, C3D_W_ANALOG, C3D_NOTE, 4, "header has %u analog values per frame, the layout used "
             "%zu channels x %zu samples", h->analog_per_frame, na, ns);
    uint64_t frame_bytes = ((uint64_t)np * 4 + (uint64_t)na * ns) * vw;
    uint64_t fit = frame_bytes ? avail / frame_bytes : 0;
    nframes = header_frames;
    /* A POINT:FRAMES of 0 is taken as not filled in, not as an empty trial. */
    int have_pf = pcount(f, "POINT", "FRAMES", 0, &v) && v >= 1;
    if (have_pf) {
        uint64_t pf = (uint64_t)v;
        /* With 16-bit storage the parameter wraps beyond 65,535 frames: the header or TRIAL
         * range, when larger and consistent modulo 65536, is the count. */
        const c3d_param *pfp = c3d_param_find(f, "POINT", "FRAMES");
        if (pfp->type == C3D_TYPE_INT && header_frames > 65535 && header_frames % 65536 == pf)
            pf = header_frames;
        if (pf != header_frames) {
            if (pf <= fit || header_frames > fit) {
                warn(r, C3D_W_FRAMES, C3D_NOTE, 8, "header frame range gives %llu frames, POINT:FRAMES "
                     "%llu; the parameter is used", (unsigned long long)header_frames,
                     (unsigned long long)pf);
                nframes = pf;
            } else {
                warn(r, C3D_W_FRAMES, C3D_LOSS, 8, "POINT:FRAMES %llu does not fit in the data; the header's "
                     "%llu frames are used", (unsigned long long)pf,
                     (unsigned long long)header_frames);
            }
        }
    }
    if (frame_bytes && nframes > fit) {
        if (fit == 0)
            return fail(r, C3D_E_TRUNCATED, r->n, "file ends at byte %llu, before the first of "
                        "%llu declared frames (%llu bytes each from byte %llu)",
                        (unsigned long long)r->n, (unsigned long long)nframes,
                        (unsigned long long)frame_bytes, (unsigned long long)data_off);
        warn(r, C3D_W_FRAMES, C3D_LOSS, r->n, "data holds %llu complete frames of the %llu declared",
             (unsigned long long)fit, (unsigned long long)nframes);
        nframes = fit;
    }
    if (frame_bytes && nframes * frame_bytes > C3D_MAX_FILE_BYTES)
        return fail(r, C3D_E_LIMIT, data_off, "data section too large");
    if (!frame_bytes && nframes > (uint64_t)UINT32_MAX)
        nframes = 0;
    in->n_frames = (size_t)nframes;
    in->data_bytes = nframes * frame_bytes;

    int rc;
    if ((rc = build_points(r)) || (rc = build_analog(r)) || (rc = build_events(r))
        || (rc = build_force_plates(r)))
        return rc;
    if (!(f->flags_open & (C3D_OPEN_METADATA_ONLY | C3D_OPEN_FRAMES_ON_DEMAND)) &&
        (rc = decode_data(r, data_off, (size_t)nframes)))
        return rc;
    return build_rotations(r);
}

/* Opens the file of n bytes whose first plen bytes are at p: all of them (src NULL), or the
 * header and parameter prefix that c3d_open_source read, the rest to come from src. */
static int open_bytes(const uint8_t *p, uint64_t plen, uint64_t n, const c3d_source *src,
                      const c3d_options *opt, c3d_file **out, c3d_error *err)
{
    rd r = {.p = p, .n = n, .plen = plen, .src = src, .err = err, .empty_budget = C3D_MAX_EMPTY_STRINGS};
    if (err) {
        err->code = 0;
        err->offset = C3D_NO_OFFSET;
        err->message[0] = 0;
    }
    if (n > C3D_MAX_FILE_BYTES)
        return fail(&r, C3D_E_LIMIT, 0, "file of %llu bytes exceeds the %llu-byte cap",
                    (unsigned long long)n, (unsigned long long)C3D_MAX_FILE_BYTES);
    if (n < C3D_BLOCK)
        return fail(&r, C3D_E_TRUNCATED, n, "file has %llu bytes, less than the 512-byte "
                    "header", (unsigned long long)n);
    if (p[1] != 0x50)
        return fail(&r, C3D_E_MALFORMED, 1, "byte 2 is 0x%02x, not the C3D key 0x50", p[1]);
    if (p[0] == 0)
        return fail(&r, C3D_E_MALFORMED, 0, "parameter section block number is 0");
    uint64_t param_off = ((uint64_t)p[0] - 1) * C3D_BLOCK;
    if (param_off + 4 > n)
        return fail(&r, C3D_E_TRUNCATED, n, "file ends before the parameter section at byte "
                    "%llu", (unsigned long long)param_off);
    if (param_off + 4 > plen)
        return fail(&r, C3D_E_ARG, C3D_NO_OFFSET, "the bytes read do not reach the parameter section");
    unsigned proc = p[param_off + 3];
    if (proc < C3D_PROC_INTEL || proc > C3D_PROC_MIPS)
        return fail(&r, proc >= 84 && proc < 100 ? C3D_E_UNSUPPORTED : C3D_E_MALFORMED,
                    param_off + 3, "processor type byte %u (expected 84 Intel, 85 DEC or 86 "
                    "MIPS)", proc);
    r.proc = (c3d_processor)proc;

    c3d_file *f = calloc(1, sizeof *f);
    if (!f)
        return fail(&r, C3D_E_NOMEM, C3D_NO_OFFSET, "out of memory");
    r.f = f;
    f->flags_open = opt ? opt->flags : 0;
    if (src && !(f->flags_open & C3D_OPEN_METADATA_ONLY))
        f->flags_open |= C3D_OPEN_FRAMES_ON_DEMAND; /* frames come with c3d_read_frames */

    c3d_header *h = &f->header;
    h->param_block = p[0];
    h->key = p[1];
    h->n_points = get_u16(p + 2, r.proc);
    h->analog_per_frame = get_u16(p + 4, r.proc);
    h->first_frame = get_u16(p + 6, r.proc);
    h->last_frame = get_u16(p + 8, r.proc);
    h->max_interp_gap = get_u16(p + 10, r.proc);
    h->scale = get_f32(p + 12, r.proc);
    h->data_start = get_u16(p + 16, r.proc);
    h->analog_samples = get_u16(p + 18, r.proc);
    h->frame_rate = get_f32(p + 20, r.proc);
    h->has_label_range = get_u16(p + 294, r.proc) == 0x3039;
    h->label_range_block = get_u16(p + 296, r.proc);
    h->has_4char_events = get_u16(p + 298, r.proc) == 0x3039;
    h->n_events = get_u16(p + 300, r.proc);
    h->n_param_blocks = p[param_off + 2];
    h->processor_byte = proc;

    /* The parameter section: its declared blocks, and no further than the data. */
    uint64_t end = param_off + (uint64_t)(h->n_param_blocks ? h->n_param_blocks : 1) * C3D_BLOCK;
    uint64_t declared = end;
    /* Writers that undercount the blocks still stop before the data: a record may run up to
     * the header's data start. */
    uint64_t data_hdr = h->data_start ? ((uint64_t)h->data_start - 1) * C3D_BLOCK : 0;
    if (data_hdr > end)
        end = data_hdr;
    if (end > n)
        end = n;
    if (end > plen)
        end = plen; /* a source's prefix holds the same section (c3d_open_source) */
    if (declared > end)
        declared = end;
    int rc = parse_params(&r, param_off + 4, declared, end);
    if (!rc)
        rc = resolve_and_decode(&r, param_off);
    if (!rc && (f->flags_open & C3D_OPEN_STRICT) && f->n_warnings)
        rc = fail(&r, C3D_E_MALFORMED, f->warnings[0].offset, "%s (strict mode)",
                  f->warnings[0].message);
    if (rc) {
        c3d_close(f);
        return rc;
    }
    *out = f;
    return 0;
}

int c3d_open_mem(const void *data, size_t size, const c3d_options *opt, c3d_file **out,
                 c3d_error *err)
{
    if (!out) {
        if (err) {
            err->code = C3D_E_ARG;
            err->offset = C3D_NO_OFFSET;
            snprintf(err->message, sizeof err->message, "no place for the handle (out is NULL)");
        }
        return C3D_E_ARG;
    }
    *out = NULL;
    if (!data && size) {
        if (err) {
            err->code = C3D_E_ARG;
            err->offset = C3D_NO_OFFSET;
            snprintf(err->message, sizeof err->message, "NULL buffer with a non-zero size");
        }
        return C3D_E_ARG;
    }
    static const uint8_t none[1];
    return open_bytes(size ? data : none, size, size, NULL, opt, out, err);
}

/* ---- reading from a source ------------------------------------------------------------------ */

static int src_read(const c3d_source *src, uint64_t off, void *buf, size_t n, c3d_error *err)
{
    if (n == 0)
        return 0;
    return src->read(src->ctx, off, buf, n, err);
}

int c3d_open_source(const c3d_source *src, const c3d_options *opt, c3d_file **out, c3d_error *err)
{
    if (err) {
        err->code = 0;
        err->offset = C3D_NO_OFFSET;
        err->message[0] = 0;
    }
    if (!out || !src || !src->read) {
        if (out)
            *out = NULL;
        if (err) {
            err->code = C3D_E_ARG;
            snprintf(err->message, sizeof err->message, "no source or no place for the handle");
        }
        return C3D_E_ARG;
    }
    *out = NULL;
    uint64_t n = src->size;
    if (n > C3D_MAX_FILE_BYTES || n < C3D_BLOCK) /* open_bytes says which */
        return open_bytes((const uint8_t *)"", 0, n, src, opt, out, err);
    /* The prefix open_bytes parses: the header block, and the parameter section up to its
     * declared end or the header's data start, whichever is further (as open_bytes bounds
     * it), within the file. */
    uint8_t hdr[C3D_BLOCK];
    int rc = src_read(src, 0, hdr, C3D_BLOCK, err);
    if (rc)
        return rc;
    uint64_t plen = C3D_BLOCK;
    if (hdr[1] == 0x50 && hdr[0] != 0) {
        uint64_t param_off = ((uint64_t)hdr[0] - 1) * C3D_BLOCK;
        uint8_t ph[4];
        if (param_off + 4 <= n) {
            if ((rc = src_read(src, param_off, ph, 4, err)))
                return rc;
            uint64_t end = param_off + (uint64_t)(ph[2] ? ph[2] : 1) * C3D_BLOCK;
            unsigned ds = ph[3] == C3D_PROC_MIPS ? (unsigned)hdr[16] << 8 | hdr[17] : (unsigned)hdr[17] << 8 | hdr[16];
            uint64_t data_hdr = ds ? ((uint64_t)ds - 1) * C3D_BLOCK : 0;
            if (data_hdr > end)
                end = data_hdr;
            if (end < param_off + 4)
                end = param_off + 4;
            plen = end < n ? end : n;
        }
    }
    uint8_t *p = malloc((size_t)plen);
    if (!p) {
        if (err) {
            err->code = C3D_E_NOMEM;
            snprintf(err->message, sizeof err->message, "out of memory for %llu bytes of parameters",
                     (unsigned long long)plen);
        }
        return C3D_E_NOMEM;
    }
    memcpy(p, hdr, C3D_BLOCK);
    rc = src_read(src, C3D_BLOCK, p + C3D_BLOCK, (size_t)(plen - C3D_BLOCK), err);
    if (!rc)
        rc = open_bytes(p, plen, n, src, opt, out, err);
    free(p);
    return rc;
}

int c3d_read_frames(const c3d_file *f, const c3d_source *src, size_t first, size_t count,
                    const c3d_frames_out *out, c3d_error *err)
{
    if (!f || !src || !src->read || !out)
        return C3D_E_ARG;
    const c3d_info *in = &f->info;
    if (first > in->n_frames || count > in->n_frames - first)
        return C3D_E_ARG;
    if (count == 0)
        return C3D_OK;
    if (in->n_points && (!out->xyz || !out->residual || !out->cameras || !out->flags || !out->fourth))
        return C3D_E_ARG;
    if (in->n_analog && in->analog_samples && (!out->analog_raw || !out->analog_scaled))
        return C3D_E_ARG;
    size_t fb = frame_size(in);
    if (fb == 0)
        return decode_frames(f, NULL, count, out->xyz, out->residual, out->cameras, out->flags, out->fourth,
                             out->analog_raw, out->analog_scaled);
    /* n_frames x frame_size is data_bytes, which open checked against the file's size. */
    uint8_t *buf = malloc(count * fb);
    if (!buf) {
        if (err) {
            err->code = C3D_E_NOMEM;
            err->offset = C3D_NO_OFFSET;
            snprintf(err->message, sizeof err->message, "out of memory for %zu frames", count);
        }
        return C3D_E_NOMEM;
    }
    int rc = src_read(src, in->data_offset + (uint64_t)first * fb, buf, count * fb, err);
    if (!rc)
        rc = decode_frames(f, buf, count, out->xyz, out->residual, out->cameras, out->flags, out->fourth,
                           out->analog_raw, out->analog_scaled);
    free(buf);
    return rc;
}

/* pread() until n bytes are in or the file ends. */
static int file_source_read(void *ctx, uint64_t off, void *buf, size_t n, c3d_error *err)
{
    const c3d_file_source *s = ctx;
    size_t got = 0;
    while (got < n) {
        ssize_t k = pread(s->fd, (unsigned char *)buf + got, n - got, (off_t)(off + got));
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            int e = errno;
            if (err) {
                char why[128];
                if (strerror_r(e, why, sizeof why) != 0)
                    snprintf(why, sizeof why, "error %d", e);
                err->code = C3D_E_IO;
                err->offset = off + got;
                snprintf(err->message, sizeof err->message, "cannot read %s at byte %llu: %s", s->path,
                         (unsigned long long)(off + got), why);
            }
            return C3D_E_IO;
        }
        if (k == 0) {
            /* Not C3D_E_TRUNCATED: the file had these bytes when it was opened, so this is
             * a read that failed (another process cut the file), not a cut C3D file. */
            if (err) {
                err->code = C3D_E_IO;
                err->offset = off + got;
                snprintf(err->message, sizeof err->message,
                         "%s ends at byte %llu, within the %zu bytes read from byte %llu: the file was "
                         "shortened while it was read (it had %llu bytes)",
                         s->path, (unsigned long long)(off + got), n, (unsigned long long)off,
                         (unsigned long long)s->src.size);
            }
            return C3D_E_IO;
        }
        got += (size_t)k;
    }
    return 0;
}

int c3d_file_source_init(c3d_file_source *s, int fd, const char *path, c3d_error *err)
{
    struct stat st;
    int e = 0;
    if (fstat(fd, &st) != 0)
        e = errno;
    else if (!S_ISREG(st.st_mode))
        e = S_ISDIR(st.st_mode) ? EISDIR : EINVAL;
    if (e) {
        if (err) {
            char why[128];
            if (strerror_r(e, why, sizeof why) != 0)
                snprintf(why, sizeof why, "error %d", e);
            err->code = C3D_E_IO;
            err->offset = C3D_NO_OFFSET;
            snprintf(err->message, sizeof err->message, "cannot read %s: %s", path, why);
        }
        return C3D_E_IO;
    }
    if ((uint64_t)st.st_size > C3D_MAX_FILE_BYTES) {
        if (err) {
            err->code = C3D_E_LIMIT;
            err->offset = 0;
            snprintf(err->message, sizeof err->message, "%s: file of %lld bytes exceeds the cap", path,
                     (long long)st.st_size);
        }
        return C3D_E_LIMIT;
    }
    s->fd = fd;
    s->path = path;
    s->src.read = file_source_read;
    s->src.ctx = s;
    s->src.size = (uint64_t)st.st_size;
    return 0;
}

/* Fills err for an I/O failure with errno value e; strerror_r because parsing runs in
 * threads. */
static int io_fail(c3d_error *err, const char *path, int e)
{
    if (err) {
        char why[128];
        if (strerror_r(e, why, sizeof why) != 0)
            snprintf(why, sizeof why, "error %d", e);
        err->code = C3D_E_IO;
        err->offset = C3D_NO_OFFSET;
        snprintf(err->message, sizeof err->message, "cannot read %s: %s", path, why);
    }
    return C3D_E_IO;
}

int c3d_open_path(const char *path, const c3d_options *opt, c3d_file **out, c3d_error *err)
{
    if (!out || !path) {
        if (out)
            *out = NULL;
        if (err) {
            err->code = C3D_E_ARG;
            err->offset = C3D_NO_OFFSET;
            snprintf(err->message, sizeof err->message, "NULL path or handle pointer");
        }
        return C3D_E_ARG;
    }
    *out = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return io_fail(err, path, errno);
    struct stat st;
    int e = 0;
    off_t size = -1;
    if (fstat(fileno(fp), &st) != 0)
        e = errno;
    else if (!S_ISREG(st.st_mode))
        e = S_ISDIR(st.st_mode) ? EISDIR : EINVAL;
    else if (fseeko(fp, 0, SEEK_END) != 0 || (size = ftello(fp)) < 0
             || fseeko(fp, 0, SEEK_SET) != 0)
        e = errno ? errno : EIO;
    if (e) {
        fclose(fp);
        return io_fail(err, path, e);
    }
    if ((uint64_t)size > C3D_MAX_FILE_BYTES || (uint64_t)size > SIZE_MAX) {
        fclose(fp);
        if (err) {
            err->code = C3D_E_LIMIT;
            err->offset = 0;
            snprintf(err->message, sizeof err->message, "file of %lld bytes exceeds the cap",
                     (long long)size);
        }
        return C3D_E_LIMIT;
    }
    uint8_t *buf = malloc(size ? (size_t)size : 1);
    if (!buf) {
        fclose(fp);
        if (err) {
            err->code = C3D_E_NOMEM;
            err->offset = C3D_NO_OFFSET;
            snprintf(err->message, sizeof err->message, "out of memory for %lld bytes",
                     (long long)size);
        }
        return C3D_E_NOMEM;
    }
    size_t got = size ? fread(buf, 1, (size_t)size, fp) : 0;
    int short_read = ferror(fp) || got != (size_t)size;
    fclose(fp);
    if (short_read) {
        free(buf);
        return io_fail(err, path, EIO);
    }
    int rc = c3d_open_mem(buf, (size_t)size, opt, out, err);
    free(buf);
    return rc;
}

void c3d_close(c3d_file *f)
{
    if (!f)
        return;
    free(f->xyz);
    free(f->residual);
    free(f->cameras);
    free(f->flags);
    free(f->fourth);
    free(f->analog_raw);
    free(f->analog_scaled);
    free(f->rotations);
    c3d_arena_chunk *c = f->arena;
    while (c) {
        c3d_arena_chunk *next = c->next;
        free(c);
        c = next;
    }
    free(f);
}

/* ---- accessors ------------------------------------------------------------------------------ */

const c3d_header *c3d_get_header(const c3d_file *f) { return f ? &f->header : NULL; }
const c3d_rotation_info *c3d_rotation_info_of(const c3d_file *f) { return f ? &f->rot : NULL; }
const char *const *c3d_rotation_labels(const c3d_file *f) { return f && f->rot.n_rotations ? f->rot_labels : NULL; }
const float *c3d_rotations(const c3d_file *f) { return f ? f->rotations : NULL; }
const c3d_info *c3d_get_info(const c3d_file *f) { return f ? &f->info : NULL; }
const c3d_point *c3d_points(const c3d_file *f) { return f ? f->points : NULL; }
const float *c3d_point_xyz(const c3d_file *f) { return f ? f->xyz : NULL; }
const float *c3d_point_residual(const c3d_file *f) { return f ? f->residual : NULL; }
const uint8_t *c3d_point_cameras(const c3d_file *f) { return f ? f->cameras : NULL; }
const uint8_t *c3d_point_flags(const c3d_file *f) { return f ? f->flags : NULL; }
const float *c3d_point_fourth(const c3d_file *f) { return f ? f->fourth : NULL; }
const c3d_analog_channel *c3d_analog_channels(const c3d_file *f) { return f ? f->channels : NULL; }
size_t c3d_analog_sample_count(const c3d_file *f) { return f ? f->analog_samples_total : 0; }
const float *c3d_analog_raw(const c3d_file *f) { return f ? f->analog_raw : NULL; }
const float *c3d_analog_scaled(const c3d_file *f) { return f ? f->analog_scaled : NULL; }
size_t c3d_group_count(const c3d_file *f) { return f ? f->n_groups : 0; }
size_t c3d_param_count(const c3d_file *f) { return f ? f->n_params : 0; }

int c3d_point_index(const c3d_file *f, const char *label, size_t *index)
{
    if (!f || !label)
        return C3D_E_NOT_FOUND;
    size_t n = strlen(label);
    while (n > 0 && label[n - 1] == ' ')
        n--;
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < f->info.n_points; i++) {
            const char *s = pass == 0 ? f->points[i].label : f->points[i].name;
            if (strlen(s) == n && memcmp(s, label, n) == 0) {
                if (index)
                    *index = i;
                return C3D_OK;
            }
        }
    return C3D_E_NOT_FOUND;
}

const c3d_event *c3d_events(const c3d_file *f, size_t *n)
{
    if (n)
        *n = f ? f->n_events : 0;
    return f && f->n_events ? f->events : NULL;
}

const c3d_force_plate *c3d_force_plates(const c3d_file *f, size_t *n)
{
    if (n)
        *n = f ? f->n_plates : 0;
    return f && f->n_plates ? f->plates : NULL;
}

const c3d_group *c3d_group_at(const c3d_file *f, size_t i)
{
    return f && i < f->n_groups ? &f->groups[i] : NULL;
}

const c3d_param *c3d_param_at(const c3d_file *f, size_t i)
{
    return f && i < f->n_params ? &f->params[i] : NULL;
}

size_t c3d_warning_count(const c3d_file *f, size_t *dropped)
{
    if (dropped)
        *dropped = f ? f->warnings_dropped : 0;
    return f ? f->n_warnings : 0;
}

const c3d_warning *c3d_warning_at(const c3d_file *f, size_t i)
{
    return f && i < f->n_warnings ? &f->warnings[i] : NULL;
}

size_t c3d_data_losses(const c3d_file *f) { return f ? f->n_losses : 0; }

const char *c3d_warning_kind_name(int code)
{
    switch (code) {
    case C3D_W_FRAMES: return "frames";
    case C3D_W_RATE: return "rate";
    case C3D_W_POINTS: return "points";
    case C3D_W_ANALOG: return "analog";
    case C3D_W_DATA_START: return "data_start";
    case C3D_W_SCALE: return "scale";
    case C3D_W_PARAM: return "parameters";
    case C3D_W_EVENTS: return "events";
    case C3D_W_FORCE_PLATE: return "force_plate";
    default: return "unknown";
    }
}
