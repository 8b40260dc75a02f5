/* ingest_c3d.c - `pitchlab import c3d`: parallel decoding, one writer, one transaction per
 * trial (ingest.h; ARCHITECTURE.md "src/ingest").
 *
 * Worker threads take files in order, read each into memory, hash it, skip it when the
 * database already holds that path with that hash, and otherwise decode it with the C3D
 * reader and convert it into the rows the writer stores (BLOBs in metres, JSON for
 * parameters).  The writer consumes results in file order, so trial ids follow the sorted
 * file list and a re-run is deterministic; workers stay at most a window ahead of it, in
 * files and in bytes (INGEST_WINDOW_BYTES), which bounds memory.  Only the writer touches SQLite. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "c3d.h"
#include "base/db.h"
#include "base/db_ckpt.h"
#include "base/hash.h"
#include "base/pool.h"
#include "ingest/ingest.h"
#include "ingest/ingest_int.h"
#include "names.h"
#include "base/progress.h"
#include "base/sbuf.h"
#include "base/version.h"

/* Results decoded ahead of the writer, per worker: enough that the workers go on through
 * the writer's short stops (a commit, the last part of a checkpoint, a time slice lost to
 * other processes) instead of waiting with a full window; the bytes below bound the memory. */
#define INGEST_WINDOW_PER_JOB 16
/* Bytes of files being decoded or waiting for the writer, at most (one file is always let
 * through, however large).  A decoded trial takes 17 bytes per marker sample and 4 per analog
 * value, about 1.1 times a floating-point file and 2.1 times an integer one, so the results
 * in flight stay below about 2.1 x this budget whatever the number or size of the files. */
#define INGEST_WINDOW_BYTES ((uint64_t)128 << 20)
#define INGEST_MAX_JOBS 64

/* ---- the file list ----------------------------------------------------------------- */

typedef struct path_list {
    char **v;
    size_t n, cap;
} path_list;

static int path_list_add(path_list *l, const char *p)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 64;
        char **v = realloc(l->v, cap * sizeof *v);
        if (!v)
            return PL_ENOMEM;
        l->v = v;
        l->cap = cap;
    }
    if (!(l->v[l->n] = strdup(p)))
        return PL_ENOMEM;
    l->n++;
    return PL_OK;
}

static void path_list_free(path_list *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
}

static int has_ext(const char *name, const char *ext)
{
    size_t n = strlen(name);
    return n > 4 && strcasecmp(name + n - 4, ext) == 0;
}

static int walk(path_list *l, const char *dir, int depth, const char *ext, pl_err *err)
{
    if (depth > 64)
        return pl_fail(err, PL_EIO, "%s: directories nested too deep (a link loop?)", dir);
    DIR *d = opendir(dir);
    if (!d)
        return pl_fail(err, PL_EIO, "%s: %s", dir, strerror(errno));
    struct dirent *e;
    int rc = PL_OK;
    while (!rc && (e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char path[PATH_MAX];
        if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= sizeof path)
            continue;
        struct stat sb;
        if (stat(path, &sb) != 0)
            continue;
        if (S_ISDIR(sb.st_mode))
            rc = walk(l, path, depth + 1, ext, err);
        else if (S_ISREG(sb.st_mode) && has_ext(e->d_name, ext))
            rc = path_list_add(l, path) ? pl_fail(err, PL_ENOMEM, "out of memory listing files") : PL_OK;
    }
    closedir(d);
    return rc;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* Absolute, resolved paths of every file named or found below a named directory, sorted
 * and without duplicates. */
static int collect(char *const *paths, int npaths, const char *ext, path_list *out, pl_err *err)
{
    path_list raw = {0};
    int rc = PL_OK;
    for (int i = 0; !rc && i < npaths; i++) {
        struct stat sb;
        if (stat(paths[i], &sb) != 0)
            rc = pl_fail(err, PL_EIO, "%s: %s", paths[i], strerror(errno));
        else if (S_ISDIR(sb.st_mode))
            rc = walk(&raw, paths[i], 0, ext, err);
        else
            rc = path_list_add(&raw, paths[i]) ? pl_fail(err, PL_ENOMEM, "out of memory") : PL_OK;
    }
    for (size_t i = 0; !rc && i < raw.n; i++) {
        char abs[PATH_MAX];
        if (!realpath(raw.v[i], abs))
            rc = pl_fail(err, PL_EIO, "%s: %s", raw.v[i], strerror(errno));
        else if (path_list_add(out, abs))
            rc = pl_fail(err, PL_ENOMEM, "out of memory");
    }
    path_list_free(&raw);
    if (rc)
        return rc;
    qsort(out->v, out->n, sizeof *out->v, cmp_str);
    size_t w = 0;
    for (size_t i = 0; i < out->n; i++) {
        if (w && strcmp(out->v[w - 1], out->v[i]) == 0)
            free(out->v[i]);
        else
            out->v[w++] = out->v[i];
    }
    out->n = w;
    return PL_OK;
}

/* ---- what the database already holds -------------------------------------------------- */

typedef struct known_trial {
    const char *path; /* points into the path list */
    char hash[33];
    long long id;     /* 0 when the path is new */
} known_trial;

static int load_known(sqlite3 *db, const path_list *files, known_trial *known, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT id, content_hash FROM trial WHERE path = ?1", &st, err);
    for (size_t i = 0; !rc && i < files->n; i++) {
        known[i].path = files->v[i];
        known[i].id = 0;
        known[i].hash[0] = '\0';
        sqlite3_bind_text(st, 1, files->v[i], -1, SQLITE_STATIC);
        if (sqlite3_step(st) == SQLITE_ROW) {
            known[i].id = sqlite3_column_int64(st, 0);
            snprintf(known[i].hash, sizeof known[i].hash, "%s", (const char *)sqlite3_column_text(st, 1));
        }
        sqlite3_reset(st);
    }
    sqlite3_finalize(st);
    return rc;
}

/* ---- the parallel decoder ------------------------------------------------------------- */

typedef struct batch {
    const path_list *files;
    known_trial *known;
    const ingest_options *opt;
    names_pattern *pattern;      /* compiled --name-pattern, or NULL */
    names_map *map;              /* marker map for model names */
    qty_ranges ranges;           /* plausibility of the file-name fields */
    ingest_trial_rec **slots;           /* slot i % window holds the result of file i */
    size_t window;
    uint64_t *sizes;             /* bytes of file i (0 when it cannot be read: the worker says why) */
    double parse_seconds[INGEST_MAX_JOBS]; /* per worker */
    blob_ctx *cx[INGEST_MAX_JOBS]; /* per worker, opened by it on its first file (NULL: none) */
} batch;

/* The pool's job: decodes file i into its slot (NULL only when out of memory). */
static int decode_job(void *arg, size_t i, size_t worker)
{
    batch *b = arg;
    double t0 = progress_now();
    ingest_trial_rec *r = b->opt->trc ? ingest_trial_rec_decode_trc(b->files->v[i], b->known[i].hash, b->map, b->pattern,
                                                      &b->ranges)
                               : ingest_trial_rec_decode(b->files->v[i], b->known[i].hash, b->map, b->pattern, &b->ranges);
    /* The BLOBs are encoded here, in parallel, for a record the writer will store: not for
     * one it refuses (damaged without --accept-damaged, changed without --replace). */
    if (r && r->status == INGEST_TRIAL_REC_NEW && (!r->damage || b->opt->accept_damaged) &&
        (!b->known[i].id || b->opt->replace)) {
        /* Without a context (out of memory) each BLOB makes its own. */
        if (!b->cx[worker] && blob_ctx_open(&b->cx[worker]) != BLOB_OK)
            b->cx[worker] = NULL;
        (void)ingest_trial_rec_encode(r, b->cx[worker]); /* out of memory: the writer encodes what is left */
    }
    b->parse_seconds[worker] += progress_now() - t0;
    b->slots[i % b->window] = r;
    return 0;
}

static int ncores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > INGEST_MAX_JOBS ? INGEST_MAX_JOBS : (int)n;
}

/* ---- the writer ----------------------------------------------------------------------- */

static void report(const ingest_options *o, const char *fmt, const char *path, const char *what)
{
    if (o->msg) {
        fprintf(o->msg, fmt, path, what);
        fputc('\n', o->msg);
    }
}

/* One line counting the imported files' warnings that lose nothing, by kind. */
static void report_notes(const ingest_options *o, const ingest_stats *st)
{
    size_t total = 0;
    for (size_t k = 0; k < INGEST_NOTE_KINDS; k++)
        total += st->notes[k];
    if (!o->msg || total == 0)
        return;
    fprintf(o->msg, "%zu warning%s that lose nothing:", total, total == 1 ? "" : "s");
    const char *sep = " ";
    for (size_t k = 1; k < INGEST_NOTE_KINDS; k++)
        if (st->notes[k]) {
            fprintf(o->msg, "%s%zu %s", sep, st->notes[k], c3d_warning_kind_name((int)k));
            sep = ", ";
        }
    if (st->notes[0])
        fprintf(o->msg, "%s%zu beyond the reader's cap", sep, st->notes[0]);
    fputs(" (listed by: pitchlab check)\n", o->msg);
}

int ingest_c3d(sqlite3 *db, char *const *paths, int npaths, const ingest_options *o, ingest_stats *st, pl_err *err)
{
    memset(st, 0, sizeof *st);
    path_list files = {0};
    const char *ext = o->trc ? ".trc" : ".c3d";
    int rc = collect(paths, npaths, ext, &files, err);
    if (rc) {
        path_list_free(&files);
        return rc;
    }
    st->files = files.n;
    if (files.n == 0) {
        path_list_free(&files);
        return pl_fail(err, PL_ENOTFOUND, "no %s files found under the paths given", ext);
    }

    batch b;
    memset(&b, 0, sizeof b);
    b.files = &files;
    b.opt = o;
    int jobs = o->jobs > 0 ? (o->jobs > INGEST_MAX_JOBS ? INGEST_MAX_JOBS : o->jobs) : ncores();
    b.window = (size_t)jobs * INGEST_WINDOW_PER_JOB;
    b.known = calloc(files.n, sizeof *b.known);
    b.slots = calloc(b.window, sizeof *b.slots);
    b.sizes = calloc(files.n, sizeof *b.sizes);
    if (!b.known || !b.slots || !b.sizes) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for %zu files", files.n);
        goto out;
    }
    if (o->name_pattern) {
        names_error nerr;
        if (names_pattern_compile(o->name_pattern, &b.pattern, &nerr) != 0) {
            rc = pl_fail(err, PL_EUSAGE, "--name-pattern: %s", nerr.message);
            goto out;
        }
        char why[512];
        if (ingest_trial_rec_check_pattern(b.pattern, why, sizeof why) != 0) {
            rc = pl_fail(err, PL_EUSAGE, "--name-pattern: %s", why);
            goto out;
        }
        if ((rc = ingest_load_ranges(db, &b.ranges, err)))
            goto out;
    }
    if (names_map_default(&b.map) != NAMES_OK) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the marker map");
        goto out;
    }
    if ((rc = ingest_shard_files(db, &o->shard, b.pattern, files.v, &files.n, &st->outside_shard, err)))
        goto out;
    if ((rc = load_known(db, &files, b.known, err)))
        goto out;
    for (size_t i = 0; i < files.n; i++) {
        struct stat sb;
        b.sizes[i] = stat(files.v[i], &sb) == 0 && sb.st_size > 0 ? (uint64_t)sb.st_size : 0;
    }
    ingest_writer w;
    if ((rc = ingest_writer_open(db, &w, err)))
        goto out;
    /* Checkpoint every 64 MiB of WAL instead of SQLite's 1,000 pages (base/db.h): each
     * checkpoint syncs, and at 1,000 pages a batch of trials would sync every few trials.
     * The checkpoints run on a thread of their own, so the writer does not wait for them
     * (base/db_ckpt.h). */
    db_ckpt *ckpt = NULL;
    rc = db_ckpt_start(db, DB_BULK_CHECKPOINT_BYTES, &ckpt, err);

    /* Workers stay at most a window ahead of the writer, in files and in bytes of the files
     * being decoded or waiting (the bytes of file i leave the budget once it is written). */
    pool *workers = NULL;
    if (!rc && pool_open((size_t)jobs, b.window, INGEST_WINDOW_BYTES, &workers))
        rc = pl_fail(err, PL_ENOMEM, "cannot start a parser thread");
    if (!rc) {
        progress bar;
        progress_start(&bar, o->progress ? o->msg : NULL, o->trc ? "import trc" : "import c3d", files.n);
        size_t submitted = 0;
        for (size_t i = 0; i < files.n; i++) {
            while (submitted < files.n && pool_room(workers, b.sizes[submitted]) &&
                   pool_submit(workers, decode_job, &b, b.sizes[submitted], NULL) == POOL_OK)
                submitted++;
            size_t seq;
            int status;
            if (pool_next(workers, &seq, &status) != POOL_OK)
                break; /* cannot happen: file i was submitted above */
            ingest_trial_rec *r = b.slots[i % b.window];
            b.slots[i % b.window] = NULL;
            if (!r) {
                /* Only an allocation failure in a worker yields no record at all. */
                st->failed++;
                report(o, "%s: %s", files.v[i], "out of memory while decoding");
                continue;
            }
            st->bytes += r->bytes;
            if (r->status == INGEST_TRIAL_REC_UNCHANGED) {
                st->unchanged++;
            } else if (r->status == INGEST_TRIAL_REC_FAILED) {
                st->failed++;
                report(o, "%s: %s", files.v[i], r->error);
                ingest_record_error(db, files.v[i], r->error_category ? r->error_category : INGEST_ERR_FORMAT, r->error_offset,
                                    0, 0, r->error);
            } else if (r->damage && !o->accept_damaged) {
                /* Refused before the --replace decision, so a complete stored trial is never
                 * replaced by a damaged file. */
                st->failed++;
                st->damaged++;
                char msg[1400];
                if (r->damage_offset >= 0)
                    snprintf(msg, sizeof msg, "offset %lld: damaged, data lost: %s; not imported%s "
                             "(--accept-damaged imports what is complete)", r->damage_offset, r->damage,
                             b.known[i].id ? ", the stored trial is kept" : "");
                else
                    snprintf(msg, sizeof msg, "damaged, data lost: %s; not imported%s (--accept-damaged "
                             "imports what is complete)", r->damage, b.known[i].id ? ", the stored trial is kept" : "");
                report(o, "%s: %s", files.v[i], msg);
                ingest_record_error(db, files.v[i], INGEST_ERR_DAMAGED, r->damage_offset, 0, 0, msg);
            } else if (b.known[i].id && !o->replace) {
                st->changed++;
                report(o, "%s: %s", files.v[i], "changed since it was imported; not replaced (use --replace)");
            } else {
                pl_err werr;
                pl_clear(&werr);
                int wrc = ingest_writer_store(&w, r, b.known[i].id, &werr);
                if (wrc) {
                    st->failed++;
                    report(o, "%s: %s", files.v[i], werr.msg);
                    ingest_record_error(db, files.v[i], INGEST_ERR_IO, -1, 0, 0, werr.msg);
                } else {
                    if (b.known[i].id)
                        st->replaced++;
                    else
                        st->imported++;
                    for (size_t k = 0; k < INGEST_NOTE_KINDS; k++)
                        st->notes[k] += r->notes[k];
                    if (r->damage) {
                        st->accepted_damaged++;
                        if (o->msg) {
                            fprintf(o->msg, "%s: ", files.v[i]);
                            if (r->damage_offset >= 0)
                                fprintf(o->msg, "offset %lld: ", r->damage_offset);
                            fprintf(o->msg, "damaged: imported what is complete (--accept-damaged); lost: %s\n",
                                    r->damage);
                        }
                    }
                }
            }
            ingest_trial_rec_free(r);
            progress_update(&bar, i + 1, st->bytes);
            /* A failed checkpoint (a full disk) stops the import; the trials stored stay. */
            if ((rc = db_ckpt_check(ckpt, err)))
                break;
        }
        progress_end(&bar);
    }
    pool_close(workers);
    for (int t = 0; t < INGEST_MAX_JOBS; t++)
        blob_ctx_close(b.cx[t]);
    for (size_t s = 0; s < b.window; s++)
        ingest_trial_rec_free(b.slots[s]);
    ingest_writer_close(&w);
    int crc = db_ckpt_stop(ckpt, NULL, rc ? NULL : err);
    if (!rc)
        rc = crc;
    for (int t = 0; t < jobs; t++)
        st->parse_seconds += b.parse_seconds[t];
    report_notes(o, st);
    if (!rc && (st->failed || st->changed))
        rc = PL_EPARTIAL;
out:
    names_pattern_free(b.pattern);
    names_map_free(b.map);
    free(b.known);
    free(b.slots);
    free(b.sizes);
    path_list_free(&files);
    return rc;
}

void ingest_record_error(sqlite3 *db, const char *file, const char *category, long long offset, long line, long field,
                         const char *message)
{
    sqlite3_stmt *st;
    const char *sql = db_query_text("sql/queries/import_error_insert.sql");
    if (!sql || sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        return;
    char now[32];
    db_now(now, sizeof now);
    sqlite3_bind_text(st, 1, file, -1, SQLITE_STATIC);
    if (offset >= 0)
        sqlite3_bind_int64(st, 2, offset);
    if (line > 0)
        sqlite3_bind_int64(st, 3, line);
    if (field > 0)
        sqlite3_bind_int64(st, 4, field);
    sqlite3_bind_text(st, 5, message, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 6, now, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 7, category, -1, SQLITE_STATIC);
    sqlite3_step(st);
    sqlite3_finalize(st);
}
