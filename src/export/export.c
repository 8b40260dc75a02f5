/* export.c - `pitchlab export` (export.h): stored trials to CSV and OpenSim files.
 *
 * A trial's full-rate signals are gathered into one table of named columns: the columns of
 * the kinematics export, read back from the text compute_kin_export_csv writes, then the
 * columns compute_dyn_export_columns returns.  Neither list is repeated here, so columns a
 * later stage adds there appear in every format.  The OpenSim writers pick their columns by
 * the naming rules of those exports (`<coord>_deg`, `<coord>_m`, `<coord>_net_nm`,
 * `<coord>_net_n`); the file layouts are the leaves importers/trc.c and importers/sto.c. */
#include "export/export.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "sto.h"
#include "trc.h"

#define EXPORT_MAX_NAME 96 /* characters of a column name */

static int prep(sqlite3 *db, const char *name, sqlite3_stmt **st, pl_err *err)
{
    const char *sql = db_query_text(name);
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    return db_prepare(db, sql, st, err);
}

static char *text_dup(const unsigned char *s) { return strdup(s ? (const char *)s : ""); }

/* ---- a table of named double columns ---------------------------------------------------- */

typedef struct xtable {
    size_t ncol, nrow, cap_col;
    char **names;
    double *v; /* nrow x ncol, built column-block-wise by xtable_add_col */
} xtable;

static void xtable_free(xtable *t)
{
    for (size_t c = 0; c < t->ncol; c++)
        free(t->names[c]);
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

static double xget(const xtable *t, size_t r, size_t c) { return t->v[r * t->ncol + c]; }

/* Appends ncol columns (names, values nrow x ncol row-major) to t, whose nrow must match
 * (or t be empty). */
static int xtable_append(xtable *t, size_t ncol, const char *const *names, const double *vals, size_t nrow,
                         pl_err *err)
{
    if (t->ncol && nrow != t->nrow)
        return pl_fail(err, PL_EDATA, "the trial's kinematics have %zu frames but its moments %zu", t->nrow, nrow);
    size_t nc = t->ncol + ncol;
    char **nn = realloc(t->names, (nc ? nc : 1) * sizeof *nn);
    if (!nn)
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    t->names = nn;
    double *nv = malloc((nrow ? nrow : 1) * (nc ? nc : 1) * sizeof *nv);
    if (!nv)
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    for (size_t r = 0; r < nrow; r++) {
        for (size_t c = 0; c < t->ncol; c++)
            nv[r * nc + c] = t->v[r * t->ncol + c];
        for (size_t c = 0; c < ncol; c++)
            nv[r * nc + t->ncol + c] = vals[r * ncol + c];
    }
    for (size_t c = 0; c < ncol; c++) {
        t->names[t->ncol + c] = strdup(names[c]);
        if (!t->names[t->ncol + c]) {
            for (size_t k = 0; k < c; k++)
                free(t->names[t->ncol + k]);
            free(nv);
            return pl_fail(err, PL_ENOMEM, "out of memory for the export");
        }
    }
    free(t->v);
    t->v = nv;
    t->ncol = nc;
    t->nrow = nrow;
    return PL_OK;
}

static long xtable_find(const xtable *t, const char *name)
{
    for (size_t c = 0; c < t->ncol; c++)
        if (!strcmp(t->names[c], name))
            return (long)c;
    return -1;
}

/* Parses the kinematics CSV (a header line of names, then rows of numbers or empty cells;
 * no quoting) into t. */
static int parse_kin_csv(const char *text, xtable *t, pl_err *err)
{
    const char *nl = strchr(text, '\n');
    if (!nl)
        return pl_fail(err, PL_EDATA, "the kinematics export has no header line");
    size_t ncol = 1;
    for (const char *p = text; p < nl; p++)
        ncol += *p == ',';
    size_t nrow = 0;
    for (const char *p = nl + 1; *p; p++)
        nrow += *p == '\n';
    char **names = calloc(ncol, sizeof *names);
    double *v = malloc((nrow ? nrow : 1) * ncol * sizeof *v);
    int rc = PL_OK;
    if (!names || !v) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
        goto out;
    }
    const char *p = text;
    for (size_t c = 0; c < ncol; c++) {
        const char *e = p;
        while (e < nl && *e != ',')
            e++;
        names[c] = strndup(p, (size_t)(e - p));
        if (!names[c]) {
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
            goto out;
        }
        p = e + 1;
    }
    p = nl + 1;
    for (size_t r = 0; r < nrow; r++) {
        for (size_t c = 0; c < ncol; c++) {
            char *end;
            double x = strtod(p, &end);
            if (end == p)
                x = NAN;
            v[r * ncol + c] = x;
            p = end;
            while (*p && *p != ',' && *p != '\n')
                p++;
            if (*p == ',')
                p++;
        }
        while (*p && *p != '\n')
            p++;
        if (*p == '\n')
            p++;
    }
    rc = xtable_append(t, ncol, (const char *const *)names, v, nrow, err);
out:
    for (size_t c = 0; names && c < ncol; c++)
        free(names[c]);
    free(names);
    free(v);
    return rc;
}

/* The full-rate columns of one trial: kinematics, then the moments of model (NULL: the
 * lagrange moments when stored; a model named explicitly must be stored). */
static int trial_frames(sqlite3 *db, long long id, const char *model, xtable *t, pl_err *err)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    int rc = compute_kin_export_csv(db, id, mem, err);
    if (fclose(mem) != 0 && !rc)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
    if (!rc)
        rc = parse_kin_csv(text, t, err);
    free(text);
    if (rc)
        return rc;
    compute_dyn_columns *m = NULL;
    pl_err derr;
    pl_clear(&derr);
    int drc = compute_dyn_export_columns(db, id, model ? model : "lagrange", &m, &derr);
    if (drc == PL_EUSAGE || (model && drc)) {
        *err = derr;
        return drc;
    }
    if (m) {
        rc = xtable_append(t, m->ncol, m->names, m->values, m->nframes, err);
        compute_dyn_columns_free(m);
    }
    return rc;
}

/* ---- trial metadata and events -------------------------------------------------------- */

#define EXPORT_MAX_EVENTS 32 /* events of one trial kept (FC, MER, BR, MIR and the foot events) */

typedef struct trial_meta {
    long long id;
    char *pitcher, *pitch_type, *throws, *path;
    double rate;
    size_t n_events;
    char event[EXPORT_MAX_EVENTS][16];
    long long ev_frame[EXPORT_MAX_EVENTS];
    double ev_time[EXPORT_MAX_EVENTS], ev_pct[EXPORT_MAX_EVENTS];
} trial_meta;

static void meta_free(trial_meta *m)
{
    free(m->pitcher);
    free(m->pitch_type);
    free(m->throws);
    free(m->path);
    memset(m, 0, sizeof *m);
}

static int load_meta(sqlite3 *db, long long id, trial_meta *m, pl_err *err)
{
    memset(m, 0, sizeof *m);
    sqlite3_stmt *st;
    int rc = prep(db, "sql/queries/export_trial.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, id);
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOTFOUND, "no trial %lld", id);
    }
    m->id = id;
    m->pitcher = text_dup(sqlite3_column_text(st, 1));
    m->pitch_type = text_dup(sqlite3_column_text(st, 2));
    m->throws = text_dup(sqlite3_column_text(st, 3));
    m->rate = sqlite3_column_double(st, 4);
    m->path = text_dup(sqlite3_column_text(st, 7));
    sqlite3_finalize(st);
    if (!m->pitcher || !m->pitch_type || !m->throws || !m->path) {
        meta_free(m);
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    }
    if ((rc = prep(db, "sql/queries/export_events.sql", &st, err))) {
        meta_free(m);
        return rc;
    }
    sqlite3_bind_int64(st, 1, id);
    while (m->n_events < EXPORT_MAX_EVENTS && sqlite3_step(st) == SQLITE_ROW) {
        size_t k = m->n_events++;
        snprintf(m->event[k], sizeof m->event[k], "%s", (const char *)sqlite3_column_text(st, 0));
        m->ev_frame[k] = sqlite3_column_int64(st, 1);
        m->ev_time[k] = sqlite3_column_double(st, 2);
        m->ev_pct[k] = sqlite3_column_double(st, 3);
    }
    sqlite3_finalize(st);
    return PL_OK;
}

static int meta_event(const trial_meta *m, const char *name)
{
    for (size_t k = 0; k < m->n_events; k++)
        if (!strcmp(m->event[k], name))
            return (int)k;
    return -1;
}

/* Percent of the pitch cycle at time t: piecewise linear through the (time, pct) pairs of FC,
 * MER, BR and MIR (so it matches either registration of the cycle), and outside FC..MIR the
 * FC-to-MIR line extended.  NaN without those four events. */
static double cycle_pct(const trial_meta *m, double t)
{
    static const char *const main_ev[4] = {"FC", "MER", "BR", "MIR"};
    double tt[4], pp[4];
    for (int k = 0; k < 4; k++) {
        int e = meta_event(m, main_ev[k]);
        if (e < 0)
            return NAN;
        tt[k] = m->ev_time[e];
        pp[k] = m->ev_pct[e];
    }
    if (!(tt[3] > tt[0]))
        return NAN;
    if (t <= tt[0] || t >= tt[3])
        return 100.0 * (t - tt[0]) / (tt[3] - tt[0]);
    for (int k = 0; k < 3; k++)
        if (t >= tt[k] && t <= tt[k + 1] && tt[k + 1] > tt[k])
            return pp[k] + (pp[k + 1] - pp[k]) * (t - tt[k]) / (tt[k + 1] - tt[k]);
    return NAN;
}

/* ---- the cycle table of one trial ---------------------------------------------------- */

static int is_key_column(const char *c)
{
    return !strcmp(c, "trial_id") || !strcmp(c, "point") || !strcmp(c, "pct") || !strcmp(c, "model");
}

/* Reads the rows of query (bound to id and model) into t; angle columns of `cycle`
 * (convert = 1) become degrees and get a unit suffix. */
static int read_cycle_query(sqlite3 *db, const char *query, long long id, const char *model, int convert, xtable *t,
                            int with_keys, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = prep(db, query, &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, id);
    if (model)
        sqlite3_bind_text(st, 2, model, -1, SQLITE_STATIC);
    int nc = sqlite3_column_count(st);
    size_t cap = 128, nrow = 0, ncol = 0;
    char **names = calloc((size_t)nc + 2, sizeof *names);
    int *src = calloc((size_t)nc + 2, sizeof *src);
    double *scale = calloc((size_t)nc + 2, sizeof *scale);
    double *v = NULL;
    if (!names || !src || !scale) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
        goto out;
    }
    const double deg = 180.0 / 3.14159265358979323846;
    for (int c = 0; c < nc; c++) {
        const char *n = sqlite3_column_name(st, c);
        int key = is_key_column(n);
        if (key && !(with_keys && (!strcmp(n, "point") || !strcmp(n, "pct"))))
            continue;
        char buf[EXPORT_MAX_NAME + 8];
        scale[ncol] = 1.0;
        if (convert && !key) {
            size_t l = strlen(n);
            int vel = l > 4 && !strcmp(n + l - 4, "_vel");
            snprintf(buf, sizeof buf, "%s%s", n, vel ? "_dps" : "_deg");
            scale[ncol] = deg;
        } else {
            snprintf(buf, sizeof buf, "%s", n);
        }
        names[ncol] = strdup(buf);
        if (!names[ncol]) {
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
            goto out;
        }
        src[ncol++] = c;
    }
    v = malloc(cap * (ncol ? ncol : 1) * sizeof *v);
    if (!v) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
        goto out;
    }
    int s;
    while ((s = sqlite3_step(st)) == SQLITE_ROW) {
        if (nrow == cap) {
            double *nv = realloc(v, 2 * cap * (ncol ? ncol : 1) * sizeof *v);
            if (!nv) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
                goto out;
            }
            v = nv;
            cap *= 2;
        }
        for (size_t c = 0; c < ncol; c++)
            v[nrow * ncol + c] = sqlite3_column_type(st, src[c]) == SQLITE_NULL
                                     ? NAN
                                     : sqlite3_column_double(st, src[c]) * scale[c];
        nrow++;
    }
    if (s != SQLITE_DONE) {
        rc = db_fail(db, query, err);
        goto out;
    }
    if (nrow == 0) {
        rc = PL_ENOTFOUND;
        goto out;
    }
    rc = xtable_append(t, ncol, (const char *const *)names, v, nrow, err);
out:
    sqlite3_finalize(st);
    for (size_t c = 0; names && c < ncol; c++)
        free(names[c]);
    free(names);
    free(src);
    free(scale);
    free(v);
    return rc;
}

static int trial_cycle(sqlite3 *db, long long id, const char *model, xtable *t, pl_err *err)
{
    int rc = read_cycle_query(db, "sql/queries/export_cycle.sql", id, NULL, 1, t, 1, err);
    if (rc == PL_ENOTFOUND)
        return pl_fail(err, PL_EDATA, "trial %lld has no pitch cycle (its events were not all found, or it "
                                      "has no kinematics; run: pitchlab compute)", id);
    if (rc)
        return rc;
    xtable mo = {0};
    rc = read_cycle_query(db, "sql/queries/export_cycle_moment.sql", id, model ? model : "lagrange", 0, &mo, 0, err);
    if (rc == PL_ENOTFOUND) {
        xtable_free(&mo);
        if (model)
            return pl_fail(err, PL_ENOTFOUND, "trial %lld has no stored %s cycle moments", id, model);
        return PL_OK;
    }
    if (!rc)
        rc = xtable_append(t, mo.ncol, (const char *const *)mo.names, mo.v, mo.nrow, err);
    xtable_free(&mo);
    /* The joint loads of the same model (MODEL.md 4b), when its dynamics stored them. */
    xtable lo = {0};
    int lrc = rc ? rc : read_cycle_query(db, "sql/queries/export_cycle_load.sql", id, model ? model : "lagrange", 0,
                                         &lo, 0, err);
    if (!rc && !lrc)
        rc = xtable_append(t, lo.ncol, (const char *const *)lo.names, lo.v, lo.nrow, err);
    else if (!rc && lrc != PL_ENOTFOUND)
        rc = lrc;
    xtable_free(&lo);
    return rc;
}

/* ---- long-format CSV ----------------------------------------------------------------- */

enum { FX_PITCHER, FX_PITCH_TYPE, FX_THROWS, FX_PCT, FX_EVENT, FX_COUNT };
static const char *const fixed_frames[FX_COUNT] = {"pitcher", "pitch_type", "throws", "pct_cycle", "event"};
static const char *const fixed_cycle[FX_COUNT] = {"pitcher", "pitch_type", "throws", NULL, NULL};

typedef struct colset {
    size_t n, cap;
    char **names;
    unsigned char *has;
} colset;

static void colset_free(colset *s)
{
    for (size_t i = 0; i < s->n; i++)
        free(s->names[i]);
    free(s->names);
    free(s->has);
}

static long colset_add(colset *s, const char *name)
{
    for (size_t i = 0; i < s->n; i++)
        if (!strcmp(s->names[i], name))
            return (long)i;
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 128;
        char **nn = realloc(s->names, cap * sizeof *nn);
        if (!nn)
            return -1;
        s->names = nn;
        unsigned char *nh = realloc(s->has, cap);
        if (!nh)
            return -1;
        s->has = nh;
        s->cap = cap;
    }
    if (!(s->names[s->n] = strdup(name)))
        return -1;
    s->has[s->n] = 0;
    return (long)s->n++;
}

static void put_num(FILE *out, double v)
{
    fputc(',', out);
    if (isfinite(v))
        fprintf(out, "%.10g", v);
}

/* A CSV field: quoted when it holds a comma, quote or line break. */
static void put_text(FILE *out, const char *s)
{
    fputc(',', out);
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, out);
        return;
    }
    fputc('"', out);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', out);
        fputc(*s, out);
    }
    fputc('"', out);
}

static int load_trial(sqlite3 *db, const export_options *o, long long id, trial_meta *m, xtable *t, pl_err *err)
{
    int rc = load_meta(db, id, m, err);
    if (rc)
        return rc;
    rc = o->cycle ? trial_cycle(db, id, o->model, t, err) : trial_frames(db, id, o->model, t, err);
    if (rc) {
        meta_free(m);
        xtable_free(t);
    }
    return rc;
}

/* The text of fixed column k (pitcher, pitch type, hand), "" when the trial has none. */
static const char *fixed_text(const trial_meta *m, int k)
{
    return k == FX_PITCHER ? m->pitcher : k == FX_PITCH_TYPE ? m->pitch_type : m->throws;
}

/* The event column of a frame: every event on it, "+"-joined in the query's order. */
static void put_events_at(FILE *out, const trial_meta *m, long long frame)
{
    char buf[EXPORT_MAX_EVENTS * 17] = "";
    for (size_t e = 0; e < m->n_events; e++)
        if (m->ev_frame[e] == frame) {
            size_t len = strlen(buf);
            snprintf(buf + len, sizeof buf - len, "%s%s", len ? "+" : "", m->event[e]);
        }
    put_text(out, buf);
}

/* The per-trial event column of event name e: "<e>_frame" (full rate) or "<e>_pct" (cycle;
 * none for FC and MIR, whose percentages are 0 and 100 by definition).  0 when none. */
static int event_column(const char *e, int cycle, char *buf, size_t n)
{
    if (cycle && (!strcmp(e, "FC") || !strcmp(e, "MIR")))
        return 0;
    size_t k = 0;
    for (; e[k] && k + 8 < n; k++)
        buf[k] = (char)tolower((unsigned char)e[k]);
    snprintf(buf + k, n - k, cycle ? "_pct" : "_frame");
    return 1;
}

/* The value of event column `name` for trial m, NaN when the trial lacks that event. */
static double event_value(const trial_meta *m, const char *name, int cycle)
{
    char buf[48];
    for (size_t e = 0; e < m->n_events; e++)
        if (event_column(m->event[e], cycle, buf, sizeof buf) && !strcmp(buf, name))
            return cycle ? m->ev_pct[e] : (double)m->ev_frame[e];
    return NAN;
}

int export_csv(sqlite3 *db, const export_options *o, FILE *out, pl_err *err)
{
    if (!db || !o || !out || (o->n_trials && !o->trials))
        return pl_fail(err, PL_EUSAGE, "export_csv: NULL argument");
    if (o->model && strcmp(o->model, "lagrange") && strcmp(o->model, "newton"))
        return pl_fail(err, PL_EUSAGE, "unknown model \"%s\" (lagrange or newton)", o->model);
    const char *const *fixed = o->cycle ? fixed_cycle : fixed_frames;
    const char *rowkey = o->cycle ? "point" : "frame";
    const char *timekey = o->cycle ? "pct" : "time_s";
    unsigned char fixed_has[FX_COUNT] = {0};
    unsigned char *ok = calloc(o->n_trials ? o->n_trials : 1, 1);
    colset cols = {0}, evcols = {0};
    int rc = PL_OK;
    size_t skipped = 0;
    if (!ok)
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    /* The four pitch events' columns come first, the others (foot events...) as they appear. */
    static const char *const main_ev[4] = {"FC", "MER", "BR", "MIR"};
    for (int k = 0; k < 4; k++) {
        char buf[48];
        if (event_column(main_ev[k], o->cycle, buf, sizeof buf) && colset_add(&evcols, buf) < 0)
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
    }
    /* Pass 1: which trials export, the union of their columns and which hold data. */
    for (size_t i = 0; !rc && i < o->n_trials; i++) {
        trial_meta m;
        xtable t = {0};
        pl_err terr;
        pl_clear(&terr);
        int trc = load_trial(db, o, o->trials[i], &m, &t, &terr);
        if (trc) {
            if (o->n_trials == 1 || trc == PL_ENOMEM || trc == PL_EUSAGE) {
                *err = terr;
                rc = trc;
                break;
            }
            if (o->msg)
                fprintf(o->msg, "pitchlab: export: trial %lld left out: %s\n", o->trials[i], terr.msg);
            skipped++;
            continue;
        }
        ok[i] = 1;
        long tcol = xtable_find(&t, timekey);
        for (int k = 0; k <= FX_THROWS; k++)
            fixed_has[k] |= fixed[k] && *fixed_text(&m, k) != '\0';
        if (fixed[FX_EVENT])
            fixed_has[FX_EVENT] |= m.n_events > 0;
        for (size_t r = 0; fixed[FX_PCT] && r < t.nrow && !fixed_has[FX_PCT]; r++)
            fixed_has[FX_PCT] = isfinite(cycle_pct(&m, tcol >= 0 ? xget(&t, r, (size_t)tcol) : NAN));
        for (size_t e = 0; e < m.n_events; e++) {
            char buf[48];
            if (!event_column(m.event[e], o->cycle, buf, sizeof buf))
                continue;
            long k = colset_add(&evcols, buf);
            if (k < 0) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
                break;
            }
            evcols.has[k] = 1;
        }
        for (size_t c = 0; !rc && c < t.ncol; c++) {
            if (!strcmp(t.names[c], rowkey) || !strcmp(t.names[c], timekey))
                continue;
            long k = colset_add(&cols, t.names[c]);
            if (k < 0) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
                break;
            }
            for (size_t r = 0; r < t.nrow && !cols.has[k]; r++)
                cols.has[k] = isfinite(xget(&t, r, c));
        }
        meta_free(&m);
        xtable_free(&t);
    }
    if (!rc && skipped == o->n_trials)
        rc = pl_fail(err, PL_EDATA, "none of the %zu trials could be exported (reasons above)", o->n_trials);
    if (rc)
        goto out;
    /* Header. */
    fputs("trial_id", out);
    for (int k = 0; k <= FX_THROWS; k++)
        if (fixed[k] && (o->all_columns || fixed_has[k]))
            fprintf(out, ",%s", fixed[k]);
    fprintf(out, ",%s,%s", rowkey, timekey);
    for (int k = FX_PCT; k < FX_COUNT; k++)
        if (fixed[k] && (o->all_columns || fixed_has[k]))
            fprintf(out, ",%s", fixed[k]);
    for (size_t c = 0; c < evcols.n; c++)
        if (o->all_columns || evcols.has[c])
            fprintf(out, ",%s", evcols.names[c]);
    for (size_t c = 0; c < cols.n; c++)
        if (o->all_columns || cols.has[c])
            fprintf(out, ",%s", cols.names[c]);
    fputc('\n', out);
    /* Pass 2: the rows. */
    long *map = malloc((cols.n ? cols.n : 1) * sizeof *map);
    double *evv = malloc((evcols.n ? evcols.n : 1) * sizeof *evv);
    if (!map || !evv) {
        free(map);
        free(evv);
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
        goto out;
    }
    for (size_t i = 0; !rc && i < o->n_trials; i++) {
        if (!ok[i])
            continue;
        trial_meta m;
        xtable t = {0};
        if ((rc = load_trial(db, o, o->trials[i], &m, &t, err)))
            break;
        for (size_t c = 0; c < cols.n; c++)
            map[c] = xtable_find(&t, cols.names[c]);
        for (size_t c = 0; c < evcols.n; c++)
            evv[c] = event_value(&m, evcols.names[c], o->cycle);
        long kcol = xtable_find(&t, rowkey), tcol = xtable_find(&t, timekey);
        for (size_t r = 0; r < t.nrow; r++) {
            double key = kcol >= 0 ? xget(&t, r, (size_t)kcol) : (double)r;
            double tm = tcol >= 0 ? xget(&t, r, (size_t)tcol) : NAN;
            fprintf(out, "%lld", m.id);
            for (int k = 0; k <= FX_THROWS; k++)
                if (fixed[k] && (o->all_columns || fixed_has[k]))
                    put_text(out, fixed_text(&m, k));
            put_num(out, key);
            put_num(out, tm);
            if (fixed[FX_PCT] && (o->all_columns || fixed_has[FX_PCT]))
                put_num(out, cycle_pct(&m, tm));
            if (fixed[FX_EVENT] && (o->all_columns || fixed_has[FX_EVENT]))
                put_events_at(out, &m, (long long)key);
            for (size_t c = 0; c < evcols.n; c++)
                if (o->all_columns || evcols.has[c])
                    put_num(out, evv[c]);
            for (size_t c = 0; c < cols.n; c++)
                if (o->all_columns || cols.has[c])
                    put_num(out, map[c] >= 0 ? xget(&t, r, (size_t)map[c]) : NAN);
            fputc('\n', out);
        }
        meta_free(&m);
        xtable_free(&t);
    }
    free(map);
    free(evv);
    if (!rc && ferror(out))
        rc = pl_fail(err, PL_EIO, "writing the CSV failed");
    if (!rc && skipped)
        rc = pl_fail(err, PL_EPARTIAL, "%zu of %zu trials were left out (reasons above)", skipped, o->n_trials);
out:
    colset_free(&cols);
    colset_free(&evcols);
    free(ok);
    return rc;
}

/* ---- OpenSim files -------------------------------------------------------------------- */

int export_trc(sqlite3 *db, long long trial_id, const char *name, FILE *out, pl_err *err)
{
    trial_meta m;
    int rc = load_meta(db, trial_id, &m, err);
    if (rc)
        return rc;
    sqlite3_stmt *st;
    if ((rc = prep(db, "sql/queries/export_trial.sql", &st, err))) {
        meta_free(&m);
        return rc;
    }
    sqlite3_bind_int64(st, 1, trial_id);
    size_t frames = 0;
    long first = 1;
    if (sqlite3_step(st) == SQLITE_ROW) {
        frames = (size_t)sqlite3_column_int64(st, 5);
        first = (long)sqlite3_column_int64(st, 6);
    }
    sqlite3_finalize(st);
    trc_data t;
    memset(&t, 0, sizeof t);
    snprintf(t.units, sizeof t.units, "mm");
    t.data_rate = t.camera_rate = t.orig_data_rate = m.rate;
    t.n_frames = frames;
    size_t cap = 0;
    if ((rc = prep(db, "sql/queries/export_markers.sql", &st, err))) {
        meta_free(&m);
        return rc;
    }
    sqlite3_bind_int64(st, 1, trial_id);
    t.frame = malloc((frames ? frames : 1) * sizeof *t.frame);
    t.time = malloc((frames ? frames : 1) * sizeof *t.time);
    if (!t.frame || !t.time)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
    for (size_t i = 0; !rc && i < frames; i++) {
        t.frame[i] = first + (long)i;
        t.time[i] = (double)i / m.rate;
    }
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        float *b = malloc((frames ? frames : 1) * 4 * sizeof *b);
        int brc = !b ? BLOB_E_NOMEM : db_column_series_f32(st, 3, frames * 4, b);
        if (brc) {
            free(b);
            rc = pl_fail(err, brc == BLOB_E_NOMEM ? PL_ENOMEM : PL_EMALFORMED, "trial %lld: marker %s: %s (%zu frames)",
                         trial_id, (const char *)sqlite3_column_text(st, 0), blob_strerror(brc), frames);
            break;
        }
        if (t.n_markers == cap) {
            size_t nc = cap ? 2 * cap : 64;
            char **nl = realloc(t.labels, nc * sizeof *nl);
            double *nx = nl ? realloc(t.xyz, (frames ? frames : 1) * nc * 3 * sizeof *nx) : NULL;
            if (nl)
                t.labels = nl;
            if (!nx) {
                free(b);
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
                break;
            }
            /* Re-lay the rows for the wider marker count. */
            for (size_t i = frames; i-- > 0;)
                for (size_t k = t.n_markers; k-- > 0;)
                    for (int a = 0; a < 3; a++)
                        nx[3 * (i * nc + k) + (size_t)a] = nx[3 * (i * cap + k) + (size_t)a];
            t.xyz = nx;
            cap = nc;
        }
        size_t k = t.n_markers;
        t.labels[k] = text_dup(sqlite3_column_text(st, 1));
        if (!t.labels[k]) {
            free(b);
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
            break;
        }
        t.n_markers++;
        for (size_t i = 0; i < frames; i++) {
            const float *s = b + 4 * i;
            int present = s[3] >= 0;
            for (int a = 0; a < 3; a++)
                t.xyz[3 * (i * cap + k) + (size_t)a] = present ? 1000.0 * (double)s[a] : NAN;
        }
        free(b);
    }
    sqlite3_finalize(st);
    if (!rc && t.n_markers == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "trial %lld has no markers to export", trial_id);
    if (!rc && cap != t.n_markers) {
        /* Compact the rows to n_markers per frame. */
        for (size_t i = 0; i < frames; i++)
            for (size_t k = 0; k < t.n_markers; k++)
                for (int a = 0; a < 3; a++)
                    t.xyz[3 * (i * t.n_markers + k) + (size_t)a] = t.xyz[3 * (i * cap + k) + (size_t)a];
    }
    if (!rc) {
        int wrc = trc_write(out, &t, name ? name : m.path);
        if (wrc == TRC_E_ARG)
            rc = pl_fail(err, PL_EDATA, "trial %lld: a marker label cannot go into a TRC file (empty, or holds a tab)",
                         trial_id);
        else if (wrc)
            rc = pl_fail(err, PL_EIO, "writing the TRC file failed");
    }
    for (size_t k = 0; k < t.n_markers; k++)
        free(t.labels[k]);
    free(t.labels);
    free(t.xyz);
    free(t.frame);
    free(t.time);
    meta_free(&m);
    return rc;
}

/* Columns of t whose name ends in suffix, renamed: the suffix replaced by repl, and for
 * the three trunk translations "trunk_x" -> "trunk_tx" (OpenSim names translations _tx). */
typedef struct pick {
    size_t n;
    long col[64];
    char name[64][EXPORT_MAX_NAME];
} pick;

static void pick_columns(const xtable *t, const char *suffix, const char *repl, pick *p)
{
    size_t ls = strlen(suffix);
    for (size_t c = 0; c < t->ncol && p->n < 64; c++) {
        size_t l = strlen(t->names[c]);
        if (l <= ls || strcmp(t->names[c] + l - ls, suffix) || l - ls + strlen(repl) + 2 >= EXPORT_MAX_NAME)
            continue;
        char base[EXPORT_MAX_NAME];
        snprintf(base, sizeof base, "%.*s", (int)(l - ls), t->names[c]);
        if (!strcmp(base, "trunk_x") || !strcmp(base, "trunk_y") || !strcmp(base, "trunk_z"))
            snprintf(p->name[p->n], EXPORT_MAX_NAME, "trunk_t%c%s", base[6], repl);
        else
            snprintf(p->name[p->n], EXPORT_MAX_NAME, "%s%s", base, repl);
        p->col[p->n++] = (long)c;
    }
}

static int write_storage(const xtable *t, const pick *p, const char *table_name, int in_degrees,
                         const char *const *description, FILE *out, pl_err *err)
{
    long tc = xtable_find(t, "time_s");
    if (tc < 0)
        return pl_fail(err, PL_EDATA, "the export has no time_s column");
    double *time = malloc((t->nrow ? t->nrow : 1) * sizeof *time);
    double *v = malloc((t->nrow ? t->nrow : 1) * (p->n ? p->n : 1) * sizeof *v);
    const char *labels[64];
    int rc = PL_OK;
    if (!time || !v) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
    } else {
        for (size_t c = 0; c < p->n; c++)
            labels[c] = p->name[c];
        for (size_t r = 0; r < t->nrow; r++) {
            time[r] = xget(t, r, (size_t)tc);
            for (size_t c = 0; c < p->n; c++)
                v[r * p->n + c] = xget(t, r, (size_t)p->col[c]);
        }
        sto_table s = {.name = table_name, .in_degrees = in_degrees, .description = description,
                       .n_rows = t->nrow, .n_cols = p->n, .labels = labels, .time = time, .values = v};
        int w = sto_write(out, &s);
        if (w == -1)
            rc = pl_fail(err, PL_EDATA, "a column name cannot go into an OpenSim storage file");
        else if (w)
            rc = pl_fail(err, PL_EIO, "writing the OpenSim file failed");
    }
    free(time);
    free(v);
    return rc;
}

int export_mot(sqlite3 *db, long long trial_id, FILE *out, pl_err *err)
{
    xtable t = {0};
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    int rc = compute_kin_export_csv(db, trial_id, mem, err);
    if (fclose(mem) != 0 && !rc)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
    if (!rc)
        rc = parse_kin_csv(text, &t, err);
    free(text);
    if (!rc) {
        pick p = {0};
        pick_columns(&t, "_m", "", &p);
        pick_columns(&t, "_deg", "", &p);
        static const char *const desc[] = {
            "Joint coordinates of a pitchlab trial (MODEL.md 3: Cardan angles with clinical signs, right-arm view).",
            "Units are S.I. units (seconds, meters), except angles: inDegrees says whether they are in degrees.",
            NULL};
        rc = write_storage(&t, &p, "Coordinates", 1, desc, out, err);
    }
    xtable_free(&t);
    return rc;
}

int export_sto(sqlite3 *db, long long trial_id, const char *model, FILE *out, pl_err *err)
{
    const char *mdl = model ? model : "lagrange";
    compute_dyn_columns *m = NULL;
    int rc = compute_dyn_export_columns(db, trial_id, mdl, &m, err);
    if (rc)
        return rc;
    xtable t = {0};
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem) {
        compute_dyn_columns_free(m);
        return pl_fail(err, PL_ENOMEM, "out of memory for the export");
    }
    rc = compute_kin_export_csv(db, trial_id, mem, err);
    if (fclose(mem) != 0 && !rc)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the export");
    if (!rc)
        rc = parse_kin_csv(text, &t, err);
    free(text);
    if (!rc)
        rc = xtable_append(&t, m->ncol, m->names, m->values, m->nframes, err);
    compute_dyn_columns_free(m);
    if (!rc) {
        pick p = {0};
        pick_columns(&t, "_net_n", "_force", &p);
        pick_columns(&t, "_net_nm", "_moment", &p);
        char line[160];
        snprintf(line, sizeof line, "Net generalized forces of a pitchlab trial, %s model (N for _force, N m for "
                                    "_moment, about each coordinate's own axis).", mdl);
        const char *desc[] = {line, NULL};
        rc = write_storage(&t, &p, "Inverse Dynamics Generalized Forces", 0, desc, out, err);
    }
    xtable_free(&t);
    return rc;
}

/* ---- views --------------------------------------------------------------------------- */

int export_view_trials(sqlite3 *db, const char *view, long long **ids, size_t *n, pl_err *err)
{
    *ids = NULL;
    *n = 0;
    if (!view || !*view || strlen(view) > 64)
        return pl_fail(err, PL_EUSAGE, "--view takes the name of a view");
    for (const char *p = view; *p; p++)
        if (!isalnum((unsigned char)*p) && *p != '_')
            return pl_fail(err, PL_EUSAGE, "--view takes a view name of letters, digits and _, not \"%s\"", view);
    if (!db_relation_exists(db, view))
        return pl_fail(err, PL_ENOTFOUND, "no view or table %s", view);
    if (!db_column_exists(db, view, "trial_id"))
        return pl_fail(err, PL_EDATA, "view %s has no trial_id column", view);
    const char *tmpl = db_query_text("sql/queries/export_view_trials.sql");
    if (!tmpl)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/export_view_trials.sql");
    const char *at = strstr(tmpl, "\"VIEW_NAME\"");
    if (!at)
        return pl_fail(err, PL_EDATA, "sql/queries/export_view_trials.sql lacks \"VIEW_NAME\"");
    size_t len = strlen(tmpl) + strlen(view) + 8;
    char *sql = malloc(len);
    if (!sql)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    snprintf(sql, len, "%.*s\"%s\"%s", (int)(at - tmpl), tmpl, view, at + strlen("\"VIEW_NAME\""));
    sqlite3_stmt *st;
    int rc = db_prepare(db, sql, &st, err);
    free(sql);
    if (rc)
        return rc;
    size_t cap = 0;
    int s;
    while ((s = sqlite3_step(st)) == SQLITE_ROW) {
        if (*n == cap) {
            size_t nc = cap ? 2 * cap : 64;
            long long *nv = realloc(*ids, nc * sizeof *nv);
            if (!nv) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory");
                break;
            }
            *ids = nv;
            cap = nc;
        }
        (*ids)[(*n)++] = sqlite3_column_int64(st, 0);
    }
    if (!rc && s != SQLITE_DONE)
        rc = db_fail(db, "the view's trials", err);
    sqlite3_finalize(st);
    if (!rc && *n == 0)
        rc = pl_fail(err, PL_EDATA, "view %s holds no trials", view);
    if (rc) {
        free(*ids);
        *ids = NULL;
        *n = 0;
    }
    return rc;
}
