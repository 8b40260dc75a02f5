/* trial_rec.c - one C3D file to the rows of one trial (ingest_int.h).  Runs in the
 * import's worker threads: it reads the file, hashes it, decodes it with the C3D reader and
 * converts it (markers to metres, float32 series for the BLOBs of src/base/blob.h, parameters to JSON).  No
 * SQLite here, so a failure leaves nothing behind but the record's error.
 *
 * Files are read with pread() in blocks (the C3D reader's file source, importers/c3d.h), never
 * mapped: a file that another process truncates while it is read gives a short read, which
 * fails the record naming the file and the byte offset, where a mapping would have faulted
 * (SIGBUS) on the first page past the new end. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "c3d.h"
#include "base/blob.h"
#include "base/hash.h"
#include "ingest/ingest_int.h"
#include "base/sbuf.h"
#include "trc.h"

static char *dup_or_null(const char *s) { return s && *s ? strdup(s) : NULL; }

/* strdup that keeps "" (labels must not be NULL). */
static char *dup_text(const char *s) { return strdup(s ? s : ""); }

/* Opens path for reading and checks that it is a regular file of a plausible size:
 * returns the descriptor and sets *len, or -1 with a message in msg (n bytes) and its
 * category in *category. */
static int open_file(const char *path, uint64_t *len, char *msg, size_t n, const char **category)
{
    *category = INGEST_ERR_IO;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(msg, n, "cannot open: %s", strerror(errno));
        return -1;
    }
    struct stat sb;
    if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
        snprintf(msg, n, "not a regular file");
        close(fd);
        return -1;
    }
    if ((uint64_t)sb.st_size > C3D_MAX_FILE_BYTES) {
        snprintf(msg, n, "size %lld is not that of a motion trial", (long long)sb.st_size);
        *category = INGEST_ERR_FORMAT;
        close(fd);
        return -1;
    }
    *len = (uint64_t)sb.st_size;
    return fd;
}

/* Bytes read per call while hashing. */
#define INGEST_TRIAL_REC_HASH_BLOCK ((size_t)1 << 20)

/* The content hash of the source's bytes, read in blocks into one buffer.  Returns 0, or a
 * c3d_status with *err filled (a short read: the file shrank). */
static int hash_source(const c3d_source *src, char hex[33], c3d_error *err)
{
    size_t bs = src->size < INGEST_TRIAL_REC_HASH_BLOCK ? (size_t)src->size : INGEST_TRIAL_REC_HASH_BLOCK;
    unsigned char *buf = malloc(bs ? bs : 1);
    if (!buf) {
        err->code = C3D_E_NOMEM;
        err->offset = C3D_NO_OFFSET;
        snprintf(err->message, sizeof err->message, "out of memory for the hash buffer");
        return C3D_E_NOMEM;
    }
    hash128_state h;
    hash128_begin(&h, (size_t)src->size);
    int rc = 0;
    for (uint64_t off = 0; !rc && off < src->size; off += bs) {
        size_t k = src->size - off < bs ? (size_t)(src->size - off) : bs;
        rc = src->read(src->ctx, off, buf, k, err);
        if (!rc)
            hash128_add(&h, buf, k);
    }
    free(buf);
    if (!rc)
        hash128_end_hex(&h, hex);
    return rc;
}

/* A source over bytes in memory (ingest_trial_rec_from_mem). */
typedef struct mem_source {
    c3d_source src;
    const unsigned char *p;
} mem_source;

static int mem_read(void *ctx, uint64_t off, void *buf, size_t n, c3d_error *err)
{
    const mem_source *m = ctx;
    if (off > m->src.size || n > m->src.size - off) {
        err->code = C3D_E_TRUNCATED;
        err->offset = off;
        snprintf(err->message, sizeof err->message, "the bytes end at %llu, within the %zu read from byte %llu",
                 (unsigned long long)m->src.size, n, (unsigned long long)off);
        return C3D_E_TRUNCATED;
    }
    memcpy(buf, m->p + off, n);
    return 0;
}

/* Fails r with the reader's error: "offset N: message" (the offset alone when known).  A
 * file that ends before what it declares lost data (damaged); one that cannot be read, or
 * memory that cannot be had, is io; anything else the reader refuses is format. */
static void fail_c3d(ingest_trial_rec *r, const c3d_error *cerr)
{
    r->status = INGEST_TRIAL_REC_FAILED;
    r->error_category = cerr->code == C3D_E_TRUNCATED                         ? INGEST_ERR_DAMAGED
                        : cerr->code == C3D_E_IO || cerr->code == C3D_E_NOMEM ? INGEST_ERR_IO
                                                                              : INGEST_ERR_FORMAT;
    r->error_offset = cerr->offset == C3D_NO_OFFSET ? -1 : (long long)cerr->offset;
    if (r->error_offset >= 0)
        snprintf(r->error, sizeof r->error, "offset %lld: %s", r->error_offset, cerr->message);
    else
        snprintf(r->error, sizeof r->error, "%s", cerr->message);
}

static void json_numbers(sbuf *b, const double *v, size_t n)
{
    sbuf_add(b, "[", 1);
    for (size_t i = 0; i < n; i++) {
        if (i)
            sbuf_add(b, ",", 1);
        sbuf_add_json_number(b, v[i]);
    }
    sbuf_add(b, "]", 1);
}

static char *take(sbuf *b)
{
    char *s = sbuf_failed(b) ? NULL : strdup(sbuf_str(b));
    sbuf_reset(b);
    return s;
}

/* Metres per unit for spelled-out (and 4-character truncated) unit words that some writers
 * store instead of "mm"/"m": "mete", "meters", "millimeters", "centimetres"; 0 otherwise. */
static double spelled_out_unit(const char *u)
{
    while (*u == ' ')
        u++;
    if (!strncasecmp(u, "met", 3))
        return 1.0;
    if (!strncasecmp(u, "mil", 3))
        return 1e-3;
    if (!strncasecmp(u, "cen", 3))
        return 1e-2;
    return 0.0;
}

static int fill_markers(ingest_trial_rec *r, const c3d_file *f, const c3d_info *in, const names_map *map)
{
    const c3d_point *pts = c3d_points(f);
    size_t np = in->n_points, nf = in->n_frames;
    r->markers = calloc(np ? np : 1, sizeof *r->markers);
    if (!r->markers)
        return -1;
    r->n_markers = np;
    for (size_t p = 0; p < np; p++) {
        ingest_trial_rec_marker *m = &r->markers[p];
        m->label = dup_text(pts[p].label);
        m->subject = dup_or_null(pts[p].subject);
        m->bare_label = dup_text(pts[p].name);
        m->description = dup_or_null(pts[p].description);
        m->kind = c3d_point_kind_name(pts[p].kind);
        m->model_name = NULL;
        if (pts[p].kind == C3D_POINT_MARKER && map &&
            names_map_lookup(map, pts[p].label, NAMES_RIGHT, &m->model_name) != NAMES_OK)
            m->model_name = NULL; /* a label too long to be a model name stays unmapped */
        m->samples = malloc((nf ? nf : 1) * 4 * sizeof(float));
        m->cameras = malloc(nf ? nf : 1);
        if (!m->label || !m->bare_label || !m->samples || !m->cameras)
            return -1;
    }
    return 0;
}

static int fill_analog(ingest_trial_rec *r, const c3d_file *f, const c3d_info *in)
{
    const c3d_analog_channel *ch = c3d_analog_channels(f);
    size_t nc = in->n_analog, ns = in->n_frames * in->analog_samples;
    r->analog = calloc(nc ? nc : 1, sizeof *r->analog);
    if (!r->analog)
        return -1;
    r->n_analog = nc;
    for (size_t c = 0; c < nc; c++) {
        ingest_trial_rec_analog *a = &r->analog[c];
        a->label = dup_text(ch[c].label);
        a->description = dup_or_null(ch[c].description);
        a->units = dup_or_null(ch[c].units);
        a->rate = in->analog_rate;
        a->scale = ch[c].scale;
        a->offset = ch[c].offset;
        a->gen_scale = in->analog_gen_scale;
        a->n_samples = ns;
        a->samples = malloc((ns ? ns : 1) * sizeof(float));
        if (!a->label || !a->samples)
            return -1;
    }
    return 0;
}

/* Frames decoded per block: the decoding buffers are this many frames, whatever the trial. */
#define INGEST_TRIAL_REC_BLOCK_FRAMES 256

/* Reads and decodes the samples of every marker and channel, INGEST_TRIAL_REC_BLOCK_FRAMES
 * frames at a time, from the source straight into the record's arrays, so a file costs its
 * record plus one block (its bytes and their decoded form), not its bytes plus a decoded
 * copy plus the record.  Returns 0, or a c3d_status with *cerr filled (C3D_E_NOMEM with an
 * empty message when a buffer could not be had). */
static int fill_samples(ingest_trial_rec *r, const c3d_file *f, const c3d_info *in, double to_metres,
                        const c3d_source *src, c3d_error *cerr)
{
    size_t np = in->n_points, nc = in->n_analog, nf = in->n_frames, spf = in->analog_samples;
    size_t pv = nc * spf;
    size_t block = nf < INGEST_TRIAL_REC_BLOCK_FRAMES ? nf : INGEST_TRIAL_REC_BLOCK_FRAMES;
    if (block == 0 || (np == 0 && pv == 0))
        return 0;
    c3d_frames_out o = {
        .xyz = malloc((block * np * 3 + 1) * sizeof(float)), .residual = malloc((block * np + 1) * sizeof(float)),
        .cameras = malloc(block * np + 1), .flags = malloc(block * np + 1),
        .fourth = malloc((block * np + 1) * sizeof(float)), .analog_raw = malloc((block * pv + 1) * sizeof(float)),
        .analog_scaled = malloc((block * pv + 1) * sizeof(float))};
    int rc = o.xyz && o.residual && o.cameras && o.flags && o.fourth && o.analog_raw && o.analog_scaled ? 0 : C3D_E_NOMEM;
    cerr->message[0] = 0;
    const c3d_point *pts = c3d_points(f);
    for (size_t first = 0; !rc && first < nf; first += block) {
        size_t count = nf - first < block ? nf - first : block;
        if ((rc = c3d_read_frames(f, src, first, count, &o, cerr)) != C3D_OK) {
            if (!cerr->message[0] && rc != C3D_E_NOMEM) { /* an argument error names nothing itself */
                cerr->code = rc;
                cerr->offset = C3D_NO_OFFSET;
                snprintf(cerr->message, sizeof cerr->message, "frames %zu to %zu: %s", first, first + count - 1,
                         c3d_strerror(rc));
            }
            break;
        }
        for (size_t p = 0; p < np; p++) {
            ingest_trial_rec_marker *m = &r->markers[p];
            /* Only marker positions are lengths; model outputs (angles, forces...) keep their units. */
            float k = pts[p].kind == C3D_POINT_MARKER ? (float)to_metres : 1.0f;
            for (size_t t = 0; t < count; t++) {
                size_t s = t * np + p;
                float *out = &m->samples[4 * (first + t)];
                if (o.flags[s] & C3D_SAMPLE_VALID) {
                    out[0] = o.xyz[3 * s] * k;
                    out[1] = o.xyz[3 * s + 1] * k;
                    out[2] = o.xyz[3 * s + 2] * k;
                    out[3] = o.residual[s] * k;
                    m->cameras[first + t] = o.cameras[s];
                    m->n_valid++;
                } else {
                    out[0] = out[1] = out[2] = 0.0f;
                    out[3] = -1.0f;
                    m->cameras[first + t] = 0;
                }
            }
        }
        for (size_t c = 0; c < nc; c++) {
            float *dst = r->analog[c].samples + first * spf;
            for (size_t k = 0; k < count * spf; k++)
                dst[k] = o.analog_scaled[k * nc + c];
        }
    }
    free(o.xyz);
    free(o.residual);
    free(o.cameras);
    free(o.flags);
    free(o.fourth);
    free(o.analog_raw);
    free(o.analog_scaled);
    return rc;
}

/* Event frame, 0-based within the trial: C3D times count from the start of the capture, at
 * which frame number 1 was taken, so absolute frame = round(time x rate) + 1. */
static long long event_frame(double time, const c3d_info *in)
{
    if (!(in->point_rate > 0) || !isfinite(time))
        return -1;
    double absolute = floor(time * in->point_rate + 0.5) + 1.0;
    double rel = absolute - (double)in->first_frame;
    return (rel >= 0 && rel < (double)in->n_frames) ? (long long)rel : -1;
}

static int fill_events(ingest_trial_rec *r, const c3d_file *f, const c3d_info *in)
{
    size_t n;
    const c3d_event *ev = c3d_events(f, &n);
    r->events = calloc(n ? n : 1, sizeof *r->events);
    if (!r->events)
        return -1;
    r->n_events = n;
    for (size_t i = 0; i < n; i++) {
        ingest_trial_rec_event *e = &r->events[i];
        e->label = dup_text(ev[i].label);
        e->context = dup_or_null(ev[i].context);
        e->time = ev[i].time;
        e->frame = event_frame(ev[i].time, in);
        e->source = ev[i].source == C3D_EVENT_HEADER ? "header" : "EVENT";
        if (!e->label)
            return -1;
    }
    return 0;
}

static int fill_plates(ingest_trial_rec *r, const c3d_file *f, const c3d_info *in)
{
    size_t n;
    const c3d_force_plate *fp = c3d_force_plates(f, &n);
    r->plates = calloc(n ? n : 1, sizeof *r->plates);
    if (!r->plates)
        return -1;
    r->n_plates = n;
    sbuf b;
    sbuf_init(&b);
    double k = in->units_to_metres > 0 ? in->units_to_metres : 1.0;
    for (size_t i = 0; i < n; i++) {
        ingest_trial_rec_plate *p = &r->plates[i];
        p->type = fp[i].type;
        double corners[12];
        for (int c = 0; c < 4; c++)
            for (int j = 0; j < 3; j++)
                corners[3 * c + j] = fp[i].corners[c][j] * k;
        json_numbers(&b, corners, 12);
        p->corners = take(&b);
        json_numbers(&b, fp[i].origin, 3);
        p->origin = take(&b);
        double chan[C3D_FP_MAX_CHANNELS];
        for (size_t c = 0; c < fp[i].n_channels && c < C3D_FP_MAX_CHANNELS; c++)
            chan[c] = fp[i].channel[c];
        json_numbers(&b, chan, fp[i].n_channels);
        p->channels = take(&b);
        if (fp[i].has_cal_matrix) {
            json_numbers(&b, fp[i].cal_matrix, fp[i].cal_rows * fp[i].cal_cols);
            p->cal_matrix = take(&b);
        }
        if (!p->corners || !p->origin || !p->channels) {
            sbuf_free(&b);
            return -1;
        }
    }
    sbuf_free(&b);
    return 0;
}

static int fill_params(ingest_trial_rec *r, const c3d_file *f)
{
    size_t n = c3d_param_count(f);
    r->params = calloc(n ? n : 1, sizeof *r->params);
    if (!r->params)
        return -1;
    r->n_params = n;
    sbuf b;
    sbuf_init(&b);
    for (size_t i = 0; i < n; i++) {
        const c3d_param *cp = c3d_param_at(f, i);
        ingest_trial_rec_param *p = &r->params[i];
        p->group = dup_text(cp->group);
        p->name = dup_text(cp->name);
        p->description = dup_or_null(cp->description);
        p->type = cp->type;
        p->locked = cp->locked;
        sbuf_add(&b, "[", 1);
        for (size_t d = 0; d < cp->n_dims; d++)
            sbuf_addf(&b, d ? ",%zu" : "%zu", cp->dims[d]);
        sbuf_add(&b, "]", 1);
        p->dims = take(&b);
        sbuf_add(&b, "[", 1);
        for (size_t v = 0; v < cp->n_values; v++) {
            if (v)
                sbuf_add(&b, ",", 1);
            if (cp->type == C3D_TYPE_CHAR)
                sbuf_add_json_string(&b, cp->strings[v]);
            else
                sbuf_add_json_number(&b, cp->values[v]);
        }
        sbuf_add(&b, "]", 1);
        p->value = take(&b);
        if (!p->group || !p->name || !p->dims || !p->value) {
            sbuf_free(&b);
            return -1;
        }
    }
    sbuf_free(&b);
    return 0;
}

/* The ROTATION poses: the first subframe of each frame, origins in metres (013_poses.sql). */
static int fill_poses(ingest_trial_rec *r, const c3d_file *f, const c3d_info *in, double to_metres)
{
    const c3d_rotation_info *ri = c3d_rotation_info_of(f);
    const float *v = c3d_rotations(f);
    const char *const *labels = c3d_rotation_labels(f);
    if (!ri->n_rotations || !v)
        return 0;
    size_t nr = ri->n_rotations, nf = in->n_frames, per = ri->ratio * nr * C3D_ROTATION_FLOATS;
    r->poses = calloc(nr, sizeof *r->poses);
    if (!r->poses)
        return -1;
    r->n_poses = nr;
    float k = (float)(to_metres > 0 ? to_metres : 1e-3);
    for (size_t p = 0; p < nr; p++) {
        ingest_trial_rec_pose *q = &r->poses[p];
        q->label = dup_text(labels[p]);
        q->ratio = ri->ratio;
        q->samples = malloc((nf ? nf : 1) * 13 * sizeof(float));
        if (!q->label || !q->samples)
            return -1;
        for (size_t t = 0; t < nf; t++) {
            const float *m = v + t * per + p * C3D_ROTATION_FLOATS;
            float *o = &q->samples[13 * t];
            int ok = m[16] >= 0;
            for (int c = 0; c < 3 && ok; c++)
                for (int j = 0; j < 3; j++)
                    ok = ok && isfinite(m[4 * c + j]);
            for (int j = 0; j < 3 && ok; j++)
                ok = isfinite(m[12 + j]);
            for (int c = 0; c < 3; c++)
                for (int j = 0; j < 3; j++)
                    o[3 * c + j] = ok ? m[4 * c + j] : NAN;
            for (int j = 0; j < 3; j++)
                o[9 + j] = ok ? m[12 + j] * k : NAN;
            o[12] = ok ? m[16] : -1.0f;
            q->n_valid += (size_t)ok;
        }
    }
    return 0;
}

/* All warnings into r->warnings; the data-losing ones also into r->damage (with the offset
 * of the first), the others counted by kind in r->notes. */
static int fill_warnings(ingest_trial_rec *r, const c3d_file *f)
{
    size_t dropped = 0, n = c3d_warning_count(f, &dropped);
    size_t losses = c3d_data_losses(f), kept_losses = 0;
    if (n == 0)
        return 0;
    sbuf b, d;
    sbuf_init(&b);
    sbuf_init(&d);
    for (size_t i = 0; i < n; i++) {
        const c3d_warning *w = c3d_warning_at(f, i);
        sbuf_addf(&b, "%s%s", i ? "; " : "", w->message);
        if (w->loses_data) {
            if (kept_losses++ == 0)
                r->damage_offset = w->offset == C3D_NO_OFFSET ? -1 : (long long)w->offset;
            sbuf_addf(&d, "%s%s", kept_losses > 1 ? "; " : "", w->message);
        } else {
            r->notes[w->code > 0 && w->code < INGEST_NOTE_KINDS ? w->code : 0]++;
        }
    }
    if (dropped)
        sbuf_addf(&b, "; and %zu more", dropped);
    if (losses > kept_losses)
        sbuf_addf(&d, "%s%zu more beyond the reader's cap on kept warnings", kept_losses ? "; and " : "",
                  losses - kept_losses);
    r->notes[0] += dropped - (losses - kept_losses);
    r->warnings = take(&b);
    int bad = !r->warnings;
    if (losses) {
        r->damage = take(&d);
        bad = bad || !r->damage;
    }
    sbuf_free(&b);
    sbuf_free(&d);
    return bad ? -1 : 0;
}


/* ---- --name-pattern fields ------------------------------------------------------------------ */

enum field_role { F_UNKNOWN = 0, F_IGNORE, F_PITCHER, F_SESSION, F_DATE, F_TYPE, F_KIND, F_NUMBER, F_SPEED,
                  F_HEIGHT, F_MASS, F_NROLES };

static const char *const role_words[F_NROLES] = {
    [F_PITCHER] = "the pitcher", [F_SESSION] = "the session", [F_DATE] = "the session", [F_TYPE] = "the pitch type",
    [F_KIND] = "the kind", [F_NUMBER] = "the pitch number", [F_SPEED] = "the ball speed", [F_HEIGHT] = "the height",
    [F_MASS] = "the body mass"};

/* What placeholder `name` stands for; *unit (NULL for a bare {speed}, which is mph) for the
 * measured ones, *stem_len the length of its unit-free stem. */
static int field_role(const char *name, const names_unit **unit, size_t *stem_len)
{
    static const struct {
        const char *name;
        int role;
    } fixed[] = {{"pitcher", F_PITCHER},      {"pitcher_id", F_PITCHER}, {"subject", F_PITCHER},
                 {"session", F_SESSION},      {"session_date", F_DATE},  {"date", F_DATE},
                 {"type", F_TYPE},            {"pitch_type", F_TYPE},    {"kind", F_KIND},
                 {"pitch", F_NUMBER},         {"pitch_number", F_NUMBER}, {"speed", F_SPEED},
                 {"ball_speed", F_SPEED}};
    static const struct {
        const char *stem;
        int role;
        names_quantity q;
    } measured[] = {{"speed", F_SPEED, NAMES_SPEED},    {"ball_speed", F_SPEED, NAMES_SPEED},
                    {"height", F_HEIGHT, NAMES_LENGTH}, {"weight", F_MASS, NAMES_MASS},
                    {"mass", F_MASS, NAMES_MASS}};
    *unit = NULL;
    *stem_len = strlen(name);
    if (name[0] == '_')
        return F_IGNORE;
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
        if (!strcasecmp(name, fixed[i].name))
            return fixed[i].role;
    size_t bl;
    const names_unit *u;
    if (names_unit_split(name, &bl, &u, NULL) != NAMES_OK)
        return F_UNKNOWN;
    for (size_t i = 0; i < sizeof measured / sizeof measured[0]; i++)
        if (strlen(measured[i].stem) == bl && !strncasecmp(name, measured[i].stem, bl) && u->quantity == measured[i].q) {
            *unit = u;
            *stem_len = bl;
            return measured[i].role;
        }
    return F_UNKNOWN;
}

int ingest_trial_rec_check_pattern(const names_pattern *p, char *msg, size_t n)
{
    int seen[F_NROLES] = {0};
    for (size_t i = 0; i < names_pattern_nfields(p); i++) {
        const char *name = names_pattern_field_name(p, i);
        const names_unit *u;
        size_t sl;
        int role = field_role(name, &u, &sl);
        if (role == F_UNKNOWN) {
            snprintf(msg, n,
                     "unknown field {%s} in \"%s\" (known: pitcher, session, session_date, pitch_type or type, "
                     "pitch or pitch_number, kind, speed (mph) or speed_UNIT, height_UNIT, weight_UNIT or mass_UNIT; "
                     "{_anything} skips a part)",
                     name, names_pattern_text(p));
            return -1;
        }
        int key = role == F_DATE ? F_SESSION : role;
        if (role != F_IGNORE && seen[key]++) {
            snprintf(msg, n, "\"%s\" names %s twice", names_pattern_text(p), role_words[role]);
            return -1;
        }
    }
    return 0;
}

/* One field's value in SI: a unit suffix (`speed_mps`, `height_cm`) is converted with the
 * units of names.h; a bare `speed` is mph, Driveline's convention, and when it is written
 * without a decimal point and reads 300 or more it is in tenths of mph (their file names
 * drop the point: "809" is 80.9 mph; no pitch reaches 300 mph).  The value must be a
 * plain decimal number within its plausibility range (when ranges is not NULL). */
static int field_si(const char *name, const char *v, const names_unit *unit, size_t stem_len, qty_kind kind,
                    const qty_ranges *ranges, double *si, char *msg, size_t n)
{
    /* Plain decimal numbers only (the CSV reader's grammar): no hex, inf, nan or spaces. */
    char *end;
    double x = *v && strspn(v, "0123456789.eE+-") == strlen(v) ? strtod(v, &end) : NAN;
    if (!isfinite(x) || *end) {
        snprintf(msg, n, "{%s} \"%.40s\" is not a number", name, v);
        return -1;
    }
    names_unit mph_unit;
    if (!unit) {
        size_t bl;
        const names_unit *u;
        if (names_unit_split("x_mph", &bl, &u, NULL) != NAMES_OK)
            return -1;
        mph_unit = *u;
        unit = &mph_unit;
        if (!strchr(v, '.') && x >= 300)
            x /= 10;
    }
    if (ranges && qty_check(ranges, kind, name, stem_len, x, unit, msg, n) != 0)
        return -1;
    *si = x * unit->to_si;
    return 0;
}

char *ingest_trial_rec_name_pitcher(const names_pattern *pattern, const char *path)
{
    names_match *m;
    if (!pattern || names_match_alloc(pattern, &m) != NAMES_OK)
        return NULL;
    const char *stem;
    size_t len;
    names_error e;
    char *code = NULL;
    names_path_stem(path, &stem, &len);
    if (names_pattern_match(m, stem, len, &e) == NAMES_OK)
        for (size_t i = 0; !code && i < names_pattern_nfields(pattern); i++) {
            const names_unit *u;
            size_t sl;
            if (field_role(names_pattern_field_name(pattern, i), &u, &sl) == F_PITCHER)
                code = strdup(names_match_value_at(m, i));
        }
    names_match_free(m);
    return code;
}

/* The fields of the file name into r->naming.  Returns 0, or -1 with a "metadata: ..."
 * message in r->error when the name does not match or a field is not what it says. */
static int fill_naming(ingest_trial_rec *r, const names_pattern *pattern, const qty_ranges *ranges)
{
    ingest_trial_rec_naming *nm = &r->naming;
    nm->ball_speed_mps = nm->height_m = nm->mass_kg = NAN;
    names_kind k = names_trial_kind(r->path);
    r->kind_from_name = k == NAMES_KIND_PITCH ? NULL : names_kind_name(k);
    if (!pattern)
        return 0;
    names_match *m;
    if (names_match_alloc(pattern, &m) != NAMES_OK) {
        snprintf(r->error, sizeof r->error, "out of memory matching the file name");
        return -1;
    }
    const char *stem;
    size_t len;
    names_error e;
    char why[400];
    int rc = 0;
    names_path_stem(r->path, &stem, &len);
    if (names_pattern_match(m, stem, len, &e) != NAMES_OK) {
        snprintf(r->error, sizeof r->error, "metadata: %.480s", e.message);
        names_match_free(m);
        return -1;
    }
    for (size_t i = 0; !rc && i < names_pattern_nfields(pattern); i++) {
        const char *name = names_pattern_field_name(pattern, i), *v = names_match_value_at(m, i);
        const names_unit *unit;
        size_t sl;
        char date[11];
        char **text = NULL;
        why[0] = '\0';
        switch (field_role(name, &unit, &sl)) {
        case F_PITCHER: text = &nm->pitcher; break;
        case F_TYPE: text = &nm->pitch_type; break;
        case F_KIND:
            if (strcmp(v, "pitch") && strcmp(v, "model") && strcmp(v, "static") && strcmp(v, "rom"))
                snprintf(why, sizeof why, "{%s} \"%.40s\" is not a kind (pitch, model, static or rom)", name, v);
            else
                text = &nm->kind;
            break;
        case F_SESSION:
        case F_DATE: {
            /* A session is an ISO 8601 date, or (only as {session}) a whole number of other
             * than 8 digits: Driveline's files number their sessions, and 8 digits are a
             * basic-form date (YYYYMMDD) that must exist. */
            size_t d = strspn(v, "0123456789");
            if (qty_iso_date(v, strlen(v), date) == 0) {
                v = date;
                text = &nm->session;
                nm->session_is_date = 1;
            } else if (field_role(name, &unit, &sl) == F_SESSION && d && v[d] == '\0' && d != 8) {
                text = &nm->session;
            } else {
                snprintf(why, sizeof why, "{%s} \"%.40s\" is not a date (YYYY-MM-DD or YYYYMMDD)%s", name, v,
                         field_role(name, &unit, &sl) == F_SESSION ? " or a session number" : "");
            }
            break;
        }
        case F_NUMBER: {
            size_t d = strspn(v, "0123456789");
            char *end;
            errno = 0;
            long long x = d && v[d] == '\0' && d < 19 ? strtoll(v, &end, 10) : 0;
            if (x < 1)
                snprintf(why, sizeof why, "{%s} \"%.40s\" is not a pitch number (1, 2, ...)", name, v);
            else
                nm->pitch_number = x;
            break;
        }
        case F_SPEED: field_si(name, v, unit, sl, QTY_BALL_SPEED, ranges, &nm->ball_speed_mps, why, sizeof why); break;
        case F_HEIGHT: field_si(name, v, unit, sl, QTY_HEIGHT, ranges, &nm->height_m, why, sizeof why); break;
        case F_MASS: field_si(name, v, unit, sl, QTY_MASS, ranges, &nm->mass_kg, why, sizeof why); break;
        default: break; /* {_skipped}; unknown names were refused when the pattern was checked */
        }
        if (why[0]) {
            snprintf(r->error, sizeof r->error, "metadata: %.480s", why);
            rc = -1;
        } else if (text && !*text && !(*text = strdup(v))) {
            snprintf(r->error, sizeof r->error, "out of memory matching the file name");
            rc = -1;
        }
    }
    names_match_free(m);
    return rc;
}

static ingest_trial_rec *new_rec(const char *path)
{
    ingest_trial_rec *r = calloc(1, sizeof *r);
    if (!r)
        return NULL;
    r->error_offset = -1;
    r->damage_offset = -1;
    r->path = strdup(path);
    if (!r->path) {
        free(r);
        return NULL;
    }
    return r;
}

/* Names, decodes and converts the bytes of src into r (status NEW or FAILED). */
static void convert(ingest_trial_rec *r, const c3d_source *src, const names_map *map, const names_pattern *pattern,
                    const qty_ranges *ranges)
{
    if (fill_naming(r, pattern, ranges) != 0) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = INGEST_ERR_METADATA;
        return;
    }
    c3d_file *f = NULL;
    c3d_error cerr;
    int rc = c3d_open_source(src, NULL, &f, &cerr);
    if (rc != C3D_OK) {
        fail_c3d(r, &cerr);
        return;
    }
    const c3d_info *in = c3d_get_info(f);
    r->point_rate = in->point_rate;
    r->analog_rate = in->n_analog ? in->analog_rate : NAN;
    r->frames = in->n_frames;
    r->first_frame = in->first_frame;
    r->point_units = strdup(in->point_units);
    int bad = !r->point_units;
    double to_metres = in->units_to_metres > 0 ? in->units_to_metres : spelled_out_unit(in->point_units);
    if (!bad && !(to_metres > 0) && in->n_points) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = INGEST_ERR_FORMAT;
        snprintf(r->error, sizeof r->error, "POINT:UNITS \"%s\" is not a length unit pitchlab knows", in->point_units);
        c3d_close(f);
        return;
    }
    bad = bad || fill_markers(r, f, in, map) || fill_analog(r, f, in);
    if (!bad && (rc = fill_samples(r, f, in, to_metres, src, &cerr)) != C3D_OK) {
        c3d_close(f);
        if (rc == C3D_E_NOMEM && !cerr.message[0]) {
            r->status = INGEST_TRIAL_REC_FAILED;
            r->error_category = INGEST_ERR_IO;
            snprintf(r->error, sizeof r->error, "out of memory while converting the trial");
        } else {
            fail_c3d(r, &cerr); /* the file changed while it was read: nothing of it is kept */
        }
        return;
    }
    bad = bad || fill_events(r, f, in) || fill_plates(r, f, in) || fill_params(r, f) || fill_warnings(r, f) ||
          fill_poses(r, f, in, to_metres);
    c3d_close(f);
    if (bad) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = INGEST_ERR_IO;
        snprintf(r->error, sizeof r->error, "out of memory while converting the trial");
        return;
    }
    r->status = INGEST_TRIAL_REC_NEW;
}

ingest_trial_rec *ingest_trial_rec_from_source(const char *path, const c3d_source *src, const char *known_hash,
                                               const names_map *map, const names_pattern *pattern,
                                               const qty_ranges *ranges)
{
    ingest_trial_rec *r = new_rec(path);
    if (!r)
        return NULL;
    r->bytes = src->size;
    c3d_error cerr;
    if (hash_source(src, r->hash, &cerr) != C3D_OK) {
        fail_c3d(r, &cerr);
        return r;
    }
    if (known_hash && *known_hash && strcmp(known_hash, r->hash) == 0) {
        r->status = INGEST_TRIAL_REC_UNCHANGED;
        return r;
    }
    convert(r, src, map, pattern, ranges);
    return r;
}

ingest_trial_rec *ingest_trial_rec_decode(const char *path, const char *known_hash, const names_map *map, const names_pattern *pattern,
                            const qty_ranges *ranges)
{
    char msg[sizeof ((ingest_trial_rec *)0)->error];
    uint64_t len = 0;
    const char *category = NULL;
    int fd = open_file(path, &len, msg, sizeof msg, &category);
    c3d_file_source fs;
    c3d_error cerr;
    if (fd >= 0 && c3d_file_source_init(&fs, fd, path, &cerr) != C3D_OK) {
        snprintf(msg, sizeof msg, "%s", cerr.message);
        category = cerr.code == C3D_E_LIMIT ? INGEST_ERR_FORMAT : INGEST_ERR_IO;
        close(fd);
        fd = -1;
    }
    if (fd < 0) {
        ingest_trial_rec *r = new_rec(path);
        if (r) {
            r->status = INGEST_TRIAL_REC_FAILED;
            r->error_category = category;
            snprintf(r->error, sizeof r->error, "%s", msg);
        }
        return r;
    }
    ingest_trial_rec *r = ingest_trial_rec_from_source(path, &fs.src, known_hash, map, pattern, ranges);
    close(fd);
    return r;
}

ingest_trial_rec *ingest_trial_rec_from_mem(const char *path, const unsigned char *buf, size_t len, const names_map *map,
                              const names_pattern *pattern, const qty_ranges *ranges)
{
    mem_source m = {.src = {.read = mem_read, .size = len}, .p = buf};
    m.src.ctx = &m;
    return ingest_trial_rec_from_source(path, &m.src, NULL, map, pattern, ranges);
}

int ingest_trial_rec_encode(ingest_trial_rec *r)
{
    if (!r || r->status != INGEST_TRIAL_REC_NEW)
        return 0;
    for (size_t i = 0; i < r->n_markers; i++) {
        ingest_trial_rec_marker *m = &r->markers[i];
        if (!m->blob && m->samples) {
            if (blob_encode_f32(m->samples, r->frames * 4, 4, &m->blob, &m->blob_len) != BLOB_OK)
                return -1;
            free(m->samples);
            m->samples = NULL;
        }
        if (!m->cameras_blob && m->cameras) {
            if (blob_encode_u8(m->cameras, r->frames, &m->cameras_blob, &m->cameras_blob_len) != BLOB_OK)
                return -1;
            free(m->cameras);
            m->cameras = NULL;
        }
    }
    for (size_t i = 0; i < r->n_analog; i++) {
        ingest_trial_rec_analog *a = &r->analog[i];
        if (!a->blob && a->samples) {
            if (blob_encode_f32(a->samples, a->n_samples, 1, &a->blob, &a->blob_len) != BLOB_OK)
                return -1;
            free(a->samples);
            a->samples = NULL;
        }
    }
    for (size_t i = 0; i < r->n_poses; i++) {
        ingest_trial_rec_pose *q = &r->poses[i];
        if (!q->blob && q->samples) {
            if (blob_encode_f32(q->samples, r->frames * 13, 13, &q->blob, &q->blob_len) != BLOB_OK)
                return -1;
            free(q->samples);
            q->samples = NULL;
        }
    }
    return 0;
}

void ingest_trial_rec_free(ingest_trial_rec *r)
{
    if (!r)
        return;
    for (size_t i = 0; i < r->n_markers; i++) {
        ingest_trial_rec_marker *m = &r->markers[i];
        free(m->label);
        free(m->subject);
        free(m->bare_label);
        free(m->description);
        free(m->samples);
        free(m->cameras);
        free(m->blob);
        free(m->cameras_blob);
    }
    for (size_t i = 0; i < r->n_analog; i++) {
        free(r->analog[i].label);
        free(r->analog[i].description);
        free(r->analog[i].units);
        free(r->analog[i].samples);
        free(r->analog[i].blob);
    }
    for (size_t i = 0; i < r->n_events; i++) {
        free(r->events[i].label);
        free(r->events[i].context);
    }
    for (size_t i = 0; i < r->n_plates; i++) {
        free(r->plates[i].corners);
        free(r->plates[i].origin);
        free(r->plates[i].channels);
        free(r->plates[i].cal_matrix);
    }
    for (size_t i = 0; i < r->n_params; i++) {
        free(r->params[i].group);
        free(r->params[i].name);
        free(r->params[i].dims);
        free(r->params[i].value);
        free(r->params[i].description);
    }
    for (size_t i = 0; i < r->n_poses; i++) {
        free(r->poses[i].label);
        free(r->poses[i].samples);
        free(r->poses[i].blob);
    }
    free(r->poses);
    free(r->markers);
    free(r->analog);
    free(r->events);
    free(r->plates);
    free(r->params);
    free(r->naming.pitcher);
    free(r->naming.session);
    free(r->naming.pitch_type);
    free(r->naming.kind);
    free(r->path);
    free(r->point_units);
    free(r->warnings);
    free(r->damage);
    free(r);
}

/* ---- TRC marker files ------------------------------------------------------------------ */

ingest_trial_rec *ingest_trial_rec_decode_trc(const char *path, const char *known_hash, const names_map *map,
                                const names_pattern *pattern, const qty_ranges *ranges)
{
    ingest_trial_rec *r = calloc(1, sizeof *r);
    if (!r)
        return NULL;
    r->error_offset = -1;
    r->path = strdup(path);
    if (!r->path) {
        free(r);
        return NULL;
    }
    /* TRC is text, parsed whole: read it into memory (never mapped, see the top). */
    uint64_t len = 0;
    int fd = open_file(path, &len, r->error, sizeof r->error, &r->error_category);
    if (fd < 0) {
        r->status = INGEST_TRIAL_REC_FAILED;
        return r;
    }
    r->bytes = len;
    c3d_file_source fs;
    c3d_error cerr;
    unsigned char *buf = NULL;
    int rrc = c3d_file_source_init(&fs, fd, path, &cerr);
    if (rrc == C3D_OK) {
        buf = malloc(len ? (size_t)len : 1);
        if (!buf) {
            rrc = C3D_E_NOMEM;
            snprintf(cerr.message, sizeof cerr.message, "out of memory for %llu bytes", (unsigned long long)len);
            cerr.offset = C3D_NO_OFFSET;
        } else if (len) {
            rrc = fs.src.read(fs.src.ctx, 0, buf, (size_t)len, &cerr);
        }
    }
    close(fd);
    if (rrc != C3D_OK) {
        free(buf);
        fail_c3d(r, &cerr);
        return r;
    }
    hash128_hex(buf, (size_t)len, r->hash);
    if (known_hash && *known_hash && strcmp(known_hash, r->hash) == 0) {
        free(buf);
        r->status = INGEST_TRIAL_REC_UNCHANGED;
        return r;
    }
    trc_data *t = NULL;
    trc_error terr;
    int rc = trc_read_mem((const char *)buf, (size_t)len, &t, &terr);
    free(buf);
    if (rc != TRC_OK) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = rc == TRC_E_TRUNCATED ? INGEST_ERR_DAMAGED : rc == TRC_E_NOMEM ? INGEST_ERR_IO : INGEST_ERR_FORMAT;
        if (terr.line > 0 && terr.column > 0)
            snprintf(r->error, sizeof r->error, "line %ld, column %ld: %s", terr.line, terr.column, terr.message);
        else if (terr.line > 0)
            snprintf(r->error, sizeof r->error, "line %ld: %s", terr.line, terr.message);
        else
            snprintf(r->error, sizeof r->error, "%s", terr.message);
        return r;
    }
    double to_metres = 0;
    if (c3d_units_to_metres(t->units, &to_metres) != C3D_OK)
        to_metres = spelled_out_unit(t->units);
    if (!(to_metres > 0)) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = INGEST_ERR_FORMAT;
        snprintf(r->error, sizeof r->error, "line 3: Units \"%s\" is not a length unit pitchlab knows", t->units);
        trc_free(t);
        return r;
    }
    r->point_rate = t->data_rate;
    r->analog_rate = NAN;
    r->frames = t->n_frames;
    r->first_frame = t->n_frames ? t->frame[0] : 1;
    r->point_units = strdup(t->units);
    size_t nf = t->n_frames, np = t->n_markers;
    r->markers = calloc(np ? np : 1, sizeof *r->markers);
    r->analog = calloc(1, sizeof *r->analog);
    r->events = calloc(1, sizeof *r->events);
    r->plates = calloc(1, sizeof *r->plates);
    r->params = calloc(1, sizeof *r->params);
    int bad = !r->point_units || !r->markers || !r->analog || !r->events || !r->plates || !r->params;
    for (size_t p = 0; !bad && p < np; p++) {
        ingest_trial_rec_marker *m = &r->markers[p];
        r->n_markers = p + 1;
        const char *colon = strchr(t->labels[p], ':');
        m->label = dup_text(t->labels[p]);
        m->subject = colon ? strndup(t->labels[p], (size_t)(colon - t->labels[p])) : NULL;
        m->bare_label = dup_text(colon ? colon + 1 : t->labels[p]);
        m->kind = c3d_point_kind_name(C3D_POINT_MARKER);
        if (map && names_map_lookup(map, t->labels[p], NAMES_RIGHT, &m->model_name) != NAMES_OK)
            m->model_name = NULL;
        m->samples = malloc((nf ? nf : 1) * 4 * sizeof(float));
        m->cameras = calloc(nf ? nf : 1, 1);
        if (!m->label || !m->bare_label || !m->samples || !m->cameras || (colon && !m->subject)) {
            bad = 1;
            break;
        }
        for (size_t i = 0; i < nf; i++) {
            const double *x = &t->xyz[3 * (i * np + p)];
            float *o = &m->samples[4 * i];
            if (isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2])) {
                o[0] = (float)(x[0] * to_metres);
                o[1] = (float)(x[1] * to_metres);
                o[2] = (float)(x[2] * to_metres);
                o[3] = 0.0f; /* TRC carries no residual: 0 is C3D's "present, not measured" */
                m->n_valid++;
            } else {
                o[0] = o[1] = o[2] = 0.0f;
                o[3] = -1.0f;
            }
        }
    }
    trc_free(t);
    if (bad) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = INGEST_ERR_IO;
        snprintf(r->error, sizeof r->error, "out of memory while converting the trial");
        return r;
    }
    if (fill_naming(r, pattern, ranges) != 0) {
        r->status = INGEST_TRIAL_REC_FAILED;
        r->error_category = INGEST_ERR_METADATA;
        return r;
    }
    r->status = INGEST_TRIAL_REC_NEW;
    return r;
}
