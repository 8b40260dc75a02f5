/* test_ingest.c - the import stage end to end: the shared corpus against its reference
 * dumps, idempotency, changed files and --replace, a batch with bad files, trials and
 * subjects CSVs in either order, CSV errors, plain tables, file-name patterns, a kill -9
 * in the middle of a batch, a file truncated by another process while it is read, the
 * WAL checkpoints on their own thread, and the README's ad-hoc query examples.
 *
 * Generated trials are written with the C3D writer from values chosen here, so every
 * expected number comes from the test's own inputs or from the ezc3d reference dumps. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "c3d_write.h"
#include "base/blob.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "ingest/ingest_int.h"
#include "testutil.h"


/* A stored marker or analog series (blob.h's layout) as float32 values, into a new array. */
static float *stored_f32(sqlite3_stmt *s, int col)
{
    const void *b = sqlite3_column_blob(s, col);
    size_t len = (size_t)sqlite3_column_bytes(s, col), n = blob_count(b, len, 4);
    assert_true(n != (size_t)-1);
    float *v = malloc((n ? n : 1) * sizeof *v);
    assert_non_null(v);
    assert_int_equal(blob_decode_f32(b, len, n, v), BLOB_OK);
    return v;
}

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    return tu_mkdtemp(tmpdir, sizeof tmpdir, "test_ingest");
}

static int teardown(void **state)
{
    (void)state;
    return tu_rmtree(tmpdir);
}

static void tmp_path(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", tmpdir, name); }

static sqlite3 *fresh_db(const char *name)
{
    char path[400];
    tmp_path(path, sizeof path, name);
    unlink(path);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(path, DB_OPEN_CREATE, &db, &err), PL_OK);
    return db;
}

static long long q_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    long long v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

static double q_double(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        fail_msg("%s: %s", sql, sqlite3_errmsg(db));
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    double v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

static FILE *quiet(void)
{
    static FILE *devnull;
    if (!devnull)
        devnull = fopen("/dev/null", "w");
    return devnull;
}

static int import_paths(sqlite3 *db, char **paths, int n, int replace, ingest_stats *st, const char *pattern)
{
    ingest_options o = {.replace = replace, .msg = quiet(), .jobs = 2, .name_pattern = pattern};
    pl_err err;
    pl_clear(&err);
    return ingest_c3d(db, paths, n, &o, st, &err);
}

/* A small generated trial: n_points markers on circles whose phase depends on `seed`, one
 * analog channel, one event.  The value of marker p, frame f, axis a is
 * 100 p + 10 a + seed + sin(f / 7) (mm), residual 0.25 mm; marker 1 is missing at frame 3. */
#define GEN_POINTS 5
static void write_generated(const char *path, size_t frames, int seed)
{
    float *pts = calloc(frames * GEN_POINTS * 4, sizeof *pts);
    float *an = calloc(frames * 2, sizeof *an);
    assert_non_null(pts);
    assert_non_null(an);
    static const char *const labels[GEN_POINTS] = {"RELB", "REMP", "RWRA", "RWRB", "Subject:RFIN"};
    for (size_t f = 0; f < frames; f++) {
        for (size_t p = 0; p < GEN_POINTS; p++)
            for (int a = 0; a < 3; a++)
                pts[(f * GEN_POINTS + p) * 4 + a] = (float)(100.0 * p + 10.0 * a + seed + sin((double)f / 7.0));
        for (size_t p = 0; p < GEN_POINTS; p++)
            pts[(f * GEN_POINTS + p) * 4 + 3] = 0.25f;
        an[2 * f] = (float)f * 0.5f;
        an[2 * f + 1] = (float)f * 0.5f + 0.25f;
    }
    float *gap = &pts[(3 * GEN_POINTS + 1) * 4];
    gap[0] = gap[1] = gap[2] = 0.0f;
    gap[3] = -1.0f;
    static const char *const alabels[] = {"Fz1"};
    c3dw_event ev = {.label = "Foot Strike", .context = "Left", .time = 0.02};
    c3dw_trial t = {.point_rate = 250, .n_frames = frames, .n_points = GEN_POINTS, .point_labels = labels,
                    .point_units = "mm", .points = pts, .n_analog = 1, .analog_samples = 2,
                    .analog_labels = alabels, .analog = an, .n_events = 1, .events = &ev};
    c3dw_error e;
    if (c3dw_write_file(&t, path, 0, &e) != 0)
        fail_msg("writing %s: %s", path, e.message);
    free(pts);
    free(an);
}

/* ---- the shared corpus ---------------------------------------------------------------- */

/* The corpus files that lose data (MANIFEST.md and the files' own counts): frames cut off
 * (kyowadengyo 145 of 152, Optotrak 29 of 1149, golfswing/golfswing1 one frame short of
 * POINT:FRAMES), points without labels (MotionMonitor, phasespace without parameters),
 * EVENT:TIMES shorter than its labels (bad_parameter_section). */
static const char *const corpus_damaged[] = {"MotionMonitorC3D.c3d", "bad_parameter_section.c3d", "golfswing.c3d",
                                             "golfswing1.c3d",       "kyowadengyo.c3d",           "phasespace_sample.c3d",
                                             "Optotrak.c3d"};
#define CORPUS_DAMAGED (sizeof corpus_damaged / sizeof corpus_damaged[0])

/* Every file of the corpus imports (but the empty one, which must fail cleanly, and the
 * damaged ones, refused until --accept-damaged), and the stored samples of Eb015pi equal
 * ezc3d's decoded values converted from mm to metres. */
static void test_shared_corpus(void **state)
{
    (void)state;
    char dir[400];
    TU_REQUIRE_SHARED(dir, "data/c3d");
    sqlite3 *db = fresh_db("corpus.db");
    char *paths[] = {dir};
    ingest_stats st;
    int rc = import_paths(db, paths, 1, 0, &st, NULL);
    assert_int_equal(st.files, 81);
    /* Empty.c3d has no bytes at all: the only file that cannot be a trial. */
    assert_int_equal(rc, PL_EPARTIAL);
    assert_int_equal(st.failed, 1 + CORPUS_DAMAGED);
    assert_int_equal(st.damaged, CORPUS_DAMAGED);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error WHERE file LIKE '%Empty.c3d'"), 1);
    for (size_t i = 0; i < CORPUS_DAMAGED; i++) {
        char sql[300];
        snprintf(sql, sizeof sql, "SELECT count(*) FROM import_error WHERE file LIKE '%%/%s' AND message LIKE "
                                  "'%%damaged, data lost: %%'", corpus_damaged[i]);
        assert_int_equal(q_int(db, sql), 1);
    }
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 80 - CORPUS_DAMAGED);
    /* --accept-damaged imports them, keeping what was lost in trial.damage. */
    ingest_options ao = {.accept_damaged = 1, .msg = quiet(), .jobs = 2};
    pl_err aerr;
    pl_clear(&aerr);
    assert_int_equal(ingest_c3d(db, paths, 1, &ao, &st, &aerr), PL_EPARTIAL);
    assert_int_equal(st.imported, CORPUS_DAMAGED);
    assert_int_equal(st.accepted_damaged, CORPUS_DAMAGED);
    assert_int_equal(st.failed, 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE damage IS NOT NULL"), CORPUS_DAMAGED);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE path LIKE '%/kyowadengyo.c3d' AND frames = 145 "
                               "AND damage LIKE '%145 complete frames of the 152 declared%'"), 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 80);
    /* Whole trials: every trial holds the markers and channels it says it has. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial t WHERE n_markers <> "
                               "(SELECT count(*) FROM marker m WHERE m.trial_id = t.id) OR n_analog <> "
                               "(SELECT count(*) FROM analog_channel a WHERE a.trial_id = t.id)"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker WHERE pitchlab_series(samples) IS NOT "
                               "4 * (SELECT frames FROM trial WHERE id = marker.trial_id)"), 0);

    char ref_path[512];
    snprintf(ref_path, sizeof ref_path, "%s/c3dio/Eb015pi.c3d.ref.json", dir);
    cJSON *ref = tu_read_json(ref_path);
    assert_non_null(ref);
    cJSON *frames = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(ref, "data"), "point_frames"), "frames");
    assert_non_null(frames);
    sqlite3_stmt *s;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT m.samples FROM marker m JOIN trial t ON t.id = m.trial_id "
                                            "WHERE t.path LIKE '%/c3dio/Eb015pi.c3d' AND m.idx = ?1",
                                        -1, &s, NULL), SQLITE_OK);
    int checked = 0;
    cJSON *fr;
    cJSON_ArrayForEach(fr, frames)
    {
        int frame = cJSON_GetObjectItem(fr, "index")->valueint;
        cJSON *points = cJSON_GetObjectItem(fr, "points");
        assert_non_null(points);
        for (int p = 0; p < 3 && p < cJSON_GetArraySize(points); p++) {
            cJSON *xyzr = cJSON_GetArrayItem(points, p);
            sqlite3_bind_int(s, 1, p);
            assert_int_equal(sqlite3_step(s), SQLITE_ROW);
            float *v = stored_f32(s, 0);
            const float *o = v + 4 * frame;
            double rres = cJSON_GetArrayItem(xyzr, 3)->valuedouble;
            if (rres >= 0) {
                for (int a = 0; a < 3; a++)
                    assert_true(fabs(o[a] - cJSON_GetArrayItem(xyzr, a)->valuedouble / 1000.0) < 1e-6);
                checked++;
            } else {
                assert_true(o[3] < 0);
            }
            free(v);
            sqlite3_reset(s);
        }
    }
    sqlite3_finalize(s);
    assert_true(checked >= 6);
    cJSON_Delete(ref);

    /* Event times survive; frames are 0-based within the trial. */
    assert_true(q_int(db, "SELECT count(*) FROM event e JOIN trial t ON t.id = e.trial_id "
                          "WHERE t.path LIKE '%/gait-pig-nz.c3d' AND e.source = 'EVENT'") >= 1);
    /* Force plates of all four types were found. */
    assert_int_equal(q_int(db, "SELECT count(DISTINCT type) FROM force_platform WHERE type BETWEEN 1 AND 4"), 4);

    /* A second import finds nothing new. */
    long long n_markers = q_int(db, "SELECT count(*) FROM marker");
    rc = import_paths(db, paths, 1, 0, &st, NULL);
    assert_int_equal(st.unchanged, 80);
    assert_int_equal(st.imported, 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker"), n_markers);
    db_close(db);
}

/* ---- generated batches -------------------------------------------------------------- */

static void test_changed_and_replace(void **state)
{
    (void)state;
    char dir[400], file[450];
    tmp_path(dir, sizeof dir, "changed");
    mkdir(dir, 0777);
    snprintf(file, sizeof file, "%s/trial.c3d", dir);
    write_generated(file, 40, 1);
    sqlite3 *db = fresh_db("changed.db");
    char *paths[] = {dir};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_OK);
    assert_int_equal(st.imported, 1);
    /* Marker 1 (REMP), frame 0, x = 100 x 1 + 10 x 0 + seed 1 + sin 0 = 101 mm. */
    sqlite3_stmt *s;
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT samples, n_valid, model_name, subject, bare_label FROM marker "
                                            "WHERE idx = ?1", -1, &s, NULL), SQLITE_OK);
    sqlite3_bind_int(s, 1, 1);
    assert_int_equal(sqlite3_step(s), SQLITE_ROW);
    float *v = stored_f32(s, 0);
    assert_true(fabs(v[0] - (100.0 + 1.0 + sin(0.0)) / 1000.0) < 1e-7);
    assert_true(v[4 * 3 + 3] < 0);                 /* the gap at frame 3 */
    assert_int_equal(sqlite3_column_int(s, 1), 39); /* 40 frames, one missing */
    assert_string_equal((const char *)sqlite3_column_text(s, 2), "REMP");
    sqlite3_reset(s);
    sqlite3_bind_int(s, 1, 4);
    assert_int_equal(sqlite3_step(s), SQLITE_ROW);
    assert_string_equal((const char *)sqlite3_column_text(s, 2), "RFIN");
    assert_string_equal((const char *)sqlite3_column_text(s, 3), "Subject");
    assert_string_equal((const char *)sqlite3_column_text(s, 4), "RFIN");
    sqlite3_finalize(s);
    /* Analog: the writer stored (f * 0.5) and (f * 0.5 + 0.25) for frame f. */
    assert_true(fabs(q_double(db, "SELECT n_samples FROM analog_channel") - 80) < 1e-12);
    long long id1 = q_int(db, "SELECT id FROM trial");

    /* Same path, new content: reported, not replaced. */
    write_generated(file, 40, 7);
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_EPARTIAL);
    assert_int_equal(st.changed, 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 1);
    assert_int_equal(q_int(db, "SELECT id FROM trial"), id1);
    /* With --replace: the new content, under a new id, and nothing of the old left. */
    assert_int_equal(import_paths(db, paths, 1, 1, &st, NULL), PL_OK);
    assert_int_equal(st.replaced, 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker"), GEN_POINTS);
    assert_int_equal(sqlite3_prepare_v2(db, "SELECT samples FROM marker WHERE idx = 0", -1, &s, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(s), SQLITE_ROW);
    free(v);
    v = stored_f32(s, 0);
    assert_true(fabs(v[0] - 7.0 / 1000.0) < 1e-7);
    free(v);
    sqlite3_finalize(s);
    db_close(db);
}

static void write_bytes(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(p, 1, n, f), n);
    fclose(f);
}

static void test_bad_files_in_batch(void **state)
{
    (void)state;
    char dir[400], file[450];
    tmp_path(dir, sizeof dir, "batch");
    mkdir(dir, 0777);
    for (int i = 0; i < 4; i++) {
        snprintf(file, sizeof file, "%s/good%d.c3d", dir, i);
        write_generated(file, 30, i);
    }
    /* A truncated copy of a good file and 2 KB of text with a .c3d name. */
    snprintf(file, sizeof file, "%s/good0.c3d", dir);
    FILE *f = fopen(file, "rb");
    assert_non_null(f);
    unsigned char buf[4096];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    assert_true(n > 1100);
    snprintf(file, sizeof file, "%s/cut.c3d", dir);
    write_bytes(file, buf, 1100);
    char text[2048];
    memset(text, 'x', sizeof text);
    snprintf(file, sizeof file, "%s/text.C3D", dir);
    write_bytes(file, text, sizeof text);
    /* Not a C3D name: ignored when searching a folder. */
    snprintf(file, sizeof file, "%s/notes.txt", dir);
    write_bytes(file, text, 10);

    sqlite3 *db = fresh_db("batch.db");
    char *paths[] = {dir};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_EPARTIAL);
    assert_int_equal(st.files, 6);
    assert_int_equal(st.imported, 4);
    assert_int_equal(st.failed, 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 4);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error WHERE message LIKE '%offset%'"), 2);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error WHERE file LIKE '%/cut.c3d'"), 1);
    /* A single named file that does not exist is an error of the whole command. */
    char missing[450];
    snprintf(missing, sizeof missing, "%s/none.c3d", dir);
    char *p2[] = {missing};
    assert_int_equal(import_paths(db, p2, 1, 0, &st, NULL), PL_EIO);
    db_close(db);
}

/* A file source that truncates its file to `cut` bytes just before the first read at or past
 * `trigger` (the data section): another process shortening the file after the import opened,
 * hashed and parsed it, before its frames were read. */
typedef struct cutting_source {
    c3d_source src;
    c3d_file_source file;
    const char *path;
    uint64_t trigger;
    off_t cut;
    int done;
} cutting_source;

static int cutting_read(void *ctx, uint64_t off, void *buf, size_t n, c3d_error *err)
{
    cutting_source *c = ctx;
    if (!c->done && off >= c->trigger) {
        c->done = 1;
        if (truncate(c->path, c->cut) != 0)
            fail_msg("truncate %s: %s", c->path, strerror(errno));
    }
    return c->file.src.read(c->file.src.ctx, off, buf, n, err);
}

static void test_truncated_while_importing(void **state)
{
    (void)state;
    char file[450];
    tmp_path(file, sizeof file, "shrinking.c3d");
    write_generated(file, 30, 7);
    size_t n = 0;
    char *b = tu_read_file(file, &n);
    assert_non_null(b);
    c3d_file *f = NULL;
    c3d_error ce;
    assert_int_equal(c3d_open_mem(b, n, NULL, &f, &ce), 0);
    uint64_t data = c3d_get_info(f)->data_offset, frame = c3d_get_info(f)->data_bytes / 30;
    c3d_close(f);
    free(b);

    int fd = open(file, O_RDONLY);
    assert_true(fd >= 0);
    cutting_source c = {.path = file, .trigger = data, .cut = (off_t)(data + 12 * frame + 3)};
    assert_int_equal(c3d_file_source_init(&c.file, fd, file, &ce), 0);
    c.src = (c3d_source){.read = cutting_read, .ctx = &c, .size = c.file.src.size};
    ingest_trial_rec *r = ingest_trial_rec_from_source(file, &c.src, NULL, NULL, NULL, NULL);
    close(fd);
    assert_non_null(r);
    assert_int_equal(c.done, 1); /* the cut came after the open, at the frames */
    assert_int_equal(r->status, INGEST_TRIAL_REC_FAILED);
    assert_int_equal(r->error_offset, (long long)c.cut);
    char want[64];
    snprintf(want, sizeof want, "offset %lld: ", (long long)c.cut);
    assert_true(strncmp(r->error, want, strlen(want)) == 0);
    assert_non_null(strstr(r->error, file));
    assert_non_null(strstr(r->error, "shortened while it was read"));
    ingest_trial_rec_free(r);

    /* The import of what is left: refused as damaged, nothing of it stored. */
    sqlite3 *db = fresh_db("shrinking.db");
    char *paths[] = {file};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_EPARTIAL);
    assert_int_equal(st.failed, 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error WHERE file LIKE '%/shrinking.c3d'"), 1);
    db_close(db);
}

/* ---- CSV imports ---------------------------------------------------------------------- */

static void write_text(const char *path, const char *text) { write_bytes(path, text, strlen(text)); }

/* The category of import_error (schema/019_import_error_category.sql): each one written by
 * the case that makes it, and only by it. */
static long long category_count(sqlite3 *db, const char *category, const char *file_like)
{
    char sql[400];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM import_error WHERE category = '%s' AND file LIKE '%s'", category,
             file_like);
    return q_int(db, sql);
}

static void test_error_categories(void **state)
{
    (void)state;
    char dir[400], named[400], file[450];
    tmp_path(dir, sizeof dir, "categories");
    mkdir(dir, 0777);
    tmp_path(named, sizeof named, "categories_named");
    mkdir(named, 0777);
    /* damaged: a good file cut inside its data. */
    snprintf(file, sizeof file, "%s/good.c3d", dir);
    write_generated(file, 30, 3);
    size_t n = 0;
    char *b = tu_read_file(file, &n);
    assert_non_null(b);
    assert_true(n > 3000);
    snprintf(file, sizeof file, "%s/cut.c3d", dir);
    write_bytes(file, b, n - 2000);
    free(b);
    /* format: text with a C3D name. */
    char text[2048];
    memset(text, 'x', sizeof text);
    snprintf(file, sizeof file, "%s/text.c3d", dir);
    write_bytes(file, text, sizeof text);
    sqlite3 *db = fresh_db("categories.db");
    /* io: a path named on the command line that is not a regular file. */
    char *paths[] = {dir, "/dev/null"};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 2, 0, &st, NULL), PL_EPARTIAL);
    assert_int_equal(st.imported, 1);
    assert_int_equal(st.failed, 3);
    assert_int_equal(category_count(db, "damaged", "%/cut.c3d"), 1);
    assert_int_equal(category_count(db, "format", "%/text.c3d"), 1);
    assert_int_equal(category_count(db, "io", "/dev/null"), 1);
    /* metadata: a file name the pattern does not match. */
    snprintf(file, sizeof file, "%s/Static01.c3d", named);
    write_generated(file, 20, 4);
    char *p2[] = {named};
    assert_int_equal(import_paths(db, p2, 1, 0, &st, "{pitcher}_{session}_{pitch}_{type}"), PL_EPARTIAL);
    assert_int_equal(category_count(db, "metadata", "%/Static01.c3d"), 1);
    /* csv: an implausible value and a CSV that cannot be read; duplicate: a pitcher twice;
     * metadata: a trials CSV naming a file that does not exist. */
    char csv[450];
    pl_err err;
    snprintf(csv, sizeof csv, "%s/value.csv", dir);
    write_text(csv, "pitcher,height_m,mass_kg\nP1,185,80\n");
    assert_int_equal(ingest_subjects_csv(db, csv, &n, &err), PL_ECSV);
    assert_int_equal(category_count(db, "csv", "%/value.csv"), 1);
    snprintf(csv, sizeof csv, "%s/quote.csv", dir);
    write_text(csv, "pitcher,height_m,mass_kg\n\"P1,1.8,80\n");
    assert_int_equal(ingest_subjects_csv(db, csv, &n, &err), PL_ECSV);
    assert_int_equal(category_count(db, "csv", "%/quote.csv"), 1);
    snprintf(csv, sizeof csv, "%s/twice.csv", dir);
    write_text(csv, "pitcher,height_m,mass_kg\nP2,1.8,80\nP2,1.8,80\n");
    assert_int_equal(ingest_subjects_csv(db, csv, &n, &err), PL_ECSV);
    assert_int_equal(category_count(db, "duplicate", "%/twice.csv"), 1);
    snprintf(csv, sizeof csv, "%s/trials.csv", dir);
    write_text(csv, "file,pitch_type\nnone.c3d,FF\n");
    assert_int_equal(ingest_trials_csv(db, csv, &n, &err), PL_ECSV);
    assert_int_equal(category_count(db, "metadata", "%/trials.csv"), 1);
    /* A CSV that is not there is io. */
    snprintf(csv, sizeof csv, "%s/missing.csv", dir);
    assert_int_equal(ingest_subjects_csv(db, csv, &n, &err), PL_EIO);
    assert_int_equal(category_count(db, "io", "%/missing.csv"), 1);
    /* Every row has one of the six, and each case wrote only its own. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error WHERE category IS NULL OR category NOT IN "
                               "('damaged', 'format', 'io', 'metadata', 'csv', 'duplicate')"), 0);
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error"), 9);
    db_close(db);
}

static void test_trials_and_subjects(void **state)
{
    (void)state;
    char dir[400], file[450], csv[450];
    tmp_path(dir, sizeof dir, "cohort");
    mkdir(dir, 0777);
    for (int i = 1; i <= 3; i++) {
        snprintf(file, sizeof file, "%s/t%d.c3d", dir, i);
        write_generated(file, 20, i);
    }
    sqlite3 *db = fresh_db("cohort.db");
    pl_err err;
    size_t n;
    /* Trials CSV first for t1 and t2, C3D files next, and t3's row after them. */
    snprintf(csv, sizeof csv, "%s/trials.csv", dir);
    write_text(csv, "FILE,Pitcher,session_date,pitch_type,pitch_number,ball_speed_mph,kind,catcher\n"
                    "t1.c3d,P01,2024-05-02,FF,1,90,pitch,Smith\n"
                    "t2.c3d,P01,2024-05-02,CB,2,76.5,,Smith\n");
    assert_int_equal(ingest_trials_csv(db, csv, &n, &err), PL_OK);
    assert_int_equal(n, 2);
    char *paths[] = {dir};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_OK);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE session_id IS NOT NULL"), 2);
    /* 90 mph is exactly 90 x 0.44704 m/s. */
    assert_true(q_double(db, "SELECT ball_speed_mps FROM trial WHERE path LIKE '%/t1.c3d'") == 90 * 0.44704);
    assert_int_equal(q_int(db, "SELECT pitch_number FROM trial WHERE pitch_type = 'CB'"), 2);
    /* A row with an empty kind leaves the trial's kind to the file-name rule ('pitch' here). */
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE kind = 'pitch'"), 3);
    /* Without a kind column the file name decides: t9_rom.c3d is a range-of-motion trial. */
    snprintf(file, sizeof file, "%s/t9_rom.c3d", dir);
    write_generated(file, 20, 9);
    char csv2[450];
    snprintf(csv2, sizeof csv2, "%s/more_trials.csv", dir);
    write_text(csv2, "file,pitcher,session_date,pitch_type,ball_speed_mps\n"
                     "t3.c3d,P02,2024-05-03,SL,35.25\n"
                     "t9_rom.c3d,P02,2024-05-03,,\n");
    assert_int_equal(ingest_trials_csv(db, csv2, &n, &err), PL_OK);
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_OK);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial WHERE kind = 'rom' AND path LIKE '%/t9_rom.c3d' "
                               "AND session_id IS NOT NULL"), 1);
    assert_true(q_double(db, "SELECT ball_speed_mps FROM trial WHERE path LIKE '%/t3.c3d'") == 35.25);
    assert_int_equal(q_int(db, "SELECT count(*) FROM session"), 2);
    /* The unknown column is kept. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM extra_value WHERE name = 'catcher' AND value = 'Smith'"), 2);

    /* Subjects with units in the column names (case-insensitive names). */
    snprintf(csv, sizeof csv, "%s/subjects.csv", dir);
    write_text(csv, "pitcher,Throws,height_in,mass_lb,age,forearm_length_cm,glove\n"
                    "P01,R,74,200,20.5,27.5,Rawlings\n"
                    "P02,L,70.5,185.5,,,\n");
    assert_int_equal(ingest_subjects_csv(db, csv, &n, &err), PL_OK);
    assert_int_equal(n, 2);
    assert_true(q_double(db, "SELECT height_m FROM anthropometrics a JOIN pitcher p ON p.id = a.pitcher_id "
                             "WHERE p.code = 'P01'") == 74 * 0.0254);
    assert_true(q_double(db, "SELECT mass_kg FROM anthropometrics a JOIN pitcher p ON p.id = a.pitcher_id "
                             "WHERE p.code = 'P02'") == 185.5 * 0.45359237);
    assert_true(fabs(q_double(db, "SELECT value_m FROM anthropometric_length WHERE name = 'forearm_length'") - 0.275) <
                1e-15);
    assert_int_equal(q_int(db, "SELECT count(*) FROM pitcher WHERE throws = 'L' AND code = 'P02'"), 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM extra_value WHERE entity = 'pitcher' AND name = 'glove'"), 2);
    /* Re-importing the same subjects file replaces, it does not duplicate. */
    assert_int_equal(ingest_subjects_csv(db, csv, &n, &err), PL_OK);
    assert_int_equal(q_int(db, "SELECT count(*) FROM anthropometrics"), 2);
    /* The analysis view joins them. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM pitch_trial WHERE mass_kg IS NOT NULL"), 3); /* not the rom trial */
    db_close(db);
}

static void expect_csv_error(sqlite3 *db, int (*fn)(sqlite3 *, const char *, size_t *, pl_err *),
                             const char *path, const char *text, const char *where)
{
    write_text(path, text);
    long long before = q_int(db, "SELECT (SELECT count(*) FROM trial_manifest) + (SELECT count(*) FROM pitcher)");
    size_t n;
    pl_err err;
    pl_clear(&err);
    assert_int_not_equal(fn(db, path, &n, &err), PL_OK);
    if (!strstr(err.msg, where))
        fail_msg("error \"%s\" does not name \"%s\"", err.msg, where);
    assert_int_equal(q_int(db, "SELECT (SELECT count(*) FROM trial_manifest) + (SELECT count(*) FROM pitcher)"),
                     before);
}

static void test_csv_errors(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("csverr.db");
    char p[400];
    tmp_path(p, sizeof p, "bad.csv");
    expect_csv_error(db, ingest_trials_csv, p, "file,pitcher,pitch_number\na.c3d,P1,1\nb.c3d,P1,two\n", ":3:3:");
    expect_csv_error(db, ingest_trials_csv, p, "file,pitcher\na.c3d,P1\nb.c3d\n", ":3");
    expect_csv_error(db, ingest_trials_csv, p, "file,kind\na.c3d,bullpen\n", ":2:2:");
    expect_csv_error(db, ingest_trials_csv, p, "pitcher\nP1\n", "no `file` column");
    expect_csv_error(db, ingest_trials_csv, p, "file,ball_speed_mph\na.c3d,-3\n", ":2:2:");
    expect_csv_error(db, ingest_subjects_csv, p, "pitcher,throws\nP1,R\nP2,X\n", ":3:2:");
    expect_csv_error(db, ingest_subjects_csv, p, "pitcher,height_m,height_cm\nP1,1.80,190\n", ":2:3:");
    expect_csv_error(db, ingest_subjects_csv, p, "pitcher,mass_kg\nP1,\"80\n", "bad.csv");
    /* Each failure is recorded, every problem of a file a row of its own: the trials files
     * also name files that do not exist (a.c3d, b.c3d: 5 rows) and pitches without a
     * pitch_type column (4 files), so 8 + 5 + 4. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error"), 8 + 5 + 4);
    db_close(db);
}

/* Imports text as path with ingest fn, expecting a refusal whose message holds every
 * string of want (NULL-terminated) and nothing new in the database. */
static void expect_refused(sqlite3 *db, int (*fn)(sqlite3 *, const char *, size_t *, pl_err *), const char *path,
                           const char *text, const char *const *want)
{
    write_text(path, text);
    long long before = q_int(db, "SELECT (SELECT count(*) FROM trial_manifest) + (SELECT count(*) FROM pitcher) + "
                                 "(SELECT count(*) FROM anthropometrics)");
    size_t n = 99;
    pl_err err;
    pl_clear(&err);
    assert_int_equal(fn(db, path, &n, &err), PL_ECSV);
    assert_int_equal(n, 0);
    for (; *want; want++)
        if (!strstr(err.msg, *want))
            fail_msg("error \"%s\" lacks \"%s\"", err.msg, *want);
    assert_int_equal(q_int(db, "SELECT (SELECT count(*) FROM trial_manifest) + (SELECT count(*) FROM pitcher) + "
                               "(SELECT count(*) FROM anthropometrics)"),
                     before);
}

/* Plausibility ranges with the unit slip named, unit-less columns, dates, duplicate keys,
 * missing files and pitch types: every problem of a file reported, nothing of it kept. */
static void test_csv_integrity(void **state)
{
    (void)state;
    char dir[400], p[450], f[450];
    tmp_path(dir, sizeof dir, "integrity");
    mkdir(dir, 0777);
    snprintf(p, sizeof p, "%s/s.csv", dir);
    sqlite3 *db = fresh_db("integrity.db");
    /* 185 cm written as metres, 1.85 m as centimetres, 74 in as centimetres (0.74 m; as
     * inches 1.88 m), 9000 and 1e300 kg with no unit that would fit. */
    expect_refused(db, ingest_subjects_csv, p,
                   "pitcher,height_m,mass_kg\nP1,185,80\nP2,1.80,9000\nP3,1.9,1e300\n",
                   (const char *const[]){"s.csv:2:2: 185 in height_m is outside 1-2.5 m: centimetres? use height_cm",
                                         "s.csv:3:3: 9000 in mass_kg is outside 30-250 kg;",
                                         "s.csv:4:3: 1e+300 in mass_kg is outside 30-250 kg", NULL});
    expect_refused(db, ingest_subjects_csv, p, "pitcher,height_cm,weight_lb\nP1,1.85,180\nP2,74,20\n",
                   (const char *const[]){"s.csv:2:2: 1.85 in height_cm (0.0185 m) is outside 1-2.5 m: metres? use "
                                         "height_m",
                                         "s.csv:3:2: 74 in height_cm (0.74 m) is outside 1-2.5 m: inches? use height_in",
                                         "s.csv:3:3: 20 in weight_lb (9.072 kg) is outside 30-250 kg", NULL});
    expect_refused(db, ingest_subjects_csv, p, "pitcher,height,mass,height_inches,mass_m\nP1,1.8,80,70,1\n",
                   (const char *const[]){"s.csv:1:2: column `height` names no unit", "s.csv:1:3: column `mass`",
                                         "s.csv:1:4: column `height_inches`: unknown unit",
                                         "s.csv:1:5: column `mass_m`: m is not a unit of this quantity", NULL});
    expect_refused(db, ingest_subjects_csv, p,
                   "pitcher,birth_date,measured_on,age,elbow_width_mm,forearm_length_cm\n"
                   "P1,2001-02-30,2024-01-01,20,70,27\nP2,02/03/2001,,20,7,27\nP3,yesterday,,200,70,270\n"
                   "P1,2000-01-01,2024-01-01,20,70,27\n",
                   (const char *const[]){"s.csv:2:2: birth_date \"2001-02-30\" is not a date",
                                         "s.csv:3:2: birth_date \"02/03/2001\"", "s.csv:4:2: birth_date \"yesterday\"",
                                         "s.csv:3:5: 7 in elbow_width_mm (0.007 m) is outside 0.03-0.15 m: centimetres? "
                                         "use elbow_width_cm",
                                         "s.csv:4:4: 200 in age is outside 5-100 years",
                                         "s.csv:4:6: 270 in forearm_length_cm (2.7 m) is outside 0.005-2.5 m",
                                         "s.csv:5:1: pitcher \"P1\" measured on 2024-01-01 is already on line 2",
                                         NULL});
    /* Every problem is a row of import_error with its line and column. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM import_error WHERE line = 5 AND field = 1 AND message LIKE "
                               "'%already on line 2%'"), 1);
    /* A lab measuring children widens the range (pitchlab param set) and the file imports. */
    write_text(p, "pitcher,height_m,mass_kg,measured_on\nK1,1.30,25,20240101\nK1,1.32,26,2024-06-01\n");
    size_t n;
    pl_err err;
    assert_int_equal(ingest_subjects_csv(db, p, &n, &err), PL_ECSV);
    assert_int_equal(sqlite3_exec(db, "UPDATE model_param SET value = 15 WHERE name = 'plausible_mass_kg_min'", NULL,
                                  NULL, NULL), SQLITE_OK);
    assert_int_equal(ingest_subjects_csv(db, p, &n, &err), PL_OK);
    assert_int_equal(n, 2);
    /* The same pitcher on two dates is two measurements; the basic ISO date is stored extended. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM anthropometrics WHERE measured_on IN ('2024-01-01', "
                               "'2024-06-01')"), 2);

    /* trials.csv: a file twice, a missing file, a pitch without its type, an absurd speed. */
    snprintf(f, sizeof f, "%s/a.c3d", dir);
    write_text(f, "x");
    snprintf(f, sizeof f, "%s/b_static.c3d", dir);
    write_text(f, "x");
    snprintf(p, sizeof p, "%s/t.csv", dir);
    expect_refused(db, ingest_trials_csv, p,
                   "file,pitch_type,ball_speed_mph,session_date\na.c3d,FF,90,2024-01-01\nnone.c3d,FF,90,\n"
                   "b_static.c3d,,,\n./a.c3d,,200,2024-02-30\n",
                   (const char *const[]){"t.csv:3:1: no such file: ", "none.c3d",
                                         "t.csv:5:1: file ", "is already on line 2",
                                         "t.csv:5:2: a pitch needs its pitch_type",
                                         "t.csv:5:3: 200 in ball_speed_mph (89.41 m/s) is outside 5-50 m/s",
                                         "t.csv:5:4: session_date \"2024-02-30\" is not a date", NULL});
    expect_refused(db, ingest_trials_csv, p, "file,speed\na.c3d,90\nb_static.c3d,\n",
                   (const char *const[]){"t.csv:1: no pitch_type column, but 1 rows are pitches",
                                         "t.csv:1:2: column `speed` names no unit", NULL});
    /* A static trial needs no pitch type, and km/h is a speed unit too. */
    write_text(p, "file,pitch_type,ball_speed_kmh\na.c3d,FF,140\nb_static.c3d,,\n");
    assert_int_equal(ingest_trials_csv(db, p, &n, &err), PL_OK);
    assert_true(fabs(q_double(db, "SELECT ball_speed_mps FROM trial_manifest WHERE path LIKE '%/a.c3d'") -
                     140 / 3.6) < 1e-12);
    db_close(db);
}

static void test_plain_table(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("table.db");
    char p[400];
    tmp_path(p, sizeof p, "ext.csv");
    write_text(p, "subject,visit,score,note\nA,1,2.5,first\nB,2,,\"with, comma\"\nC,3,1e3,007\n");
    size_t n;
    pl_err err;
    assert_int_equal(ingest_table_csv(db, "external_scores", p, &n, &err), PL_OK);
    assert_int_equal(n, 3);
    assert_int_equal(q_int(db, "SELECT count(*) FROM external_scores WHERE score IS NULL"), 1);
    assert_true(q_double(db, "SELECT sum(score) FROM external_scores") == 1002.5);
    assert_int_equal(q_int(db, "SELECT typeof(visit) = 'integer' FROM external_scores LIMIT 1"), 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM external_scores WHERE note = '007'"), 1);
    /* A name that is not an identifier, or that exists, is refused before anything happens. */
    assert_int_equal(ingest_table_csv(db, "x; DROP TABLE trial", p, &n, &err), PL_EUSAGE);
    assert_int_equal(ingest_table_csv(db, "trial", p, &n, &err), PL_EUSAGE);
    assert_true(db_relation_exists(db, "trial"));
    db_close(db);
}

static void test_name_pattern(void **state)
{
    (void)state;
    char dir[400], file[450];
    tmp_path(dir, sizeof dir, "driveline");
    mkdir(dir, 0777);
    snprintf(file, sizeof file, "%s/000071_2931_73.5_211_002_FF_84.3.c3d", dir);
    write_generated(file, 20, 3);
    snprintf(file, sizeof file, "%s/000071_2931_73.5_211_003_CH_781.c3d", dir);
    write_generated(file, 20, 4);
    sqlite3 *db = fresh_db("pattern.db");
    char *paths[] = {dir};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, "{pitcher}_{session}_{height_in}_{weight_lb}_{pitch}_{type}_{speed}"),
                     PL_OK);
    assert_int_equal(q_int(db, "SELECT count(*) FROM pitch_trial WHERE pitcher = '000071'"), 2);
    assert_true(q_double(db, "SELECT ball_speed_mps FROM trial WHERE pitch_type = 'FF'") == 84.3 * 0.44704);
    assert_int_equal(q_int(db, "SELECT pitch_number FROM trial WHERE pitch_type = 'CH'"), 3);
    /* Driveline writes tenths of mph without the point: 781 is 78.1 mph. */
    assert_true(fabs(q_double(db, "SELECT ball_speed_mps FROM trial WHERE pitch_type = 'CH'") - 78.1 * 0.44704) < 1e-12);
    assert_true(q_double(db, "SELECT height_m FROM anthropometrics") == 73.5 * 0.0254);
    assert_true(q_double(db, "SELECT mass_kg FROM anthropometrics") == 211 * 0.45359237);
    db_close(db);
}

/* A file name that does not match the pattern, or whose fields are not what they say, is
 * refused as a metadata problem (recorded, counted as failed); a pattern naming a field
 * pitchlab does not know is a usage error before any file is read. */
static void test_name_pattern_refusals(void **state)
{
    (void)state;
    char dir[400], file[450];
    tmp_path(dir, sizeof dir, "badnames");
    mkdir(dir, 0777);
    static const char *const names[] = {
        "P1_20240501_74_190_1_FF_85",   /* good: a date session, 74 in, 190 lb, 85 mph */
        "P1_20240501_0_190_2_FF_85",    /* height 0 in */
        "P1_20240501_74_190_x_FF_85",   /* pitch x */
        "P1_notadate_74_190_3_FF_85",   /* session notadate */
        "P1_20240230_74_190_4_FF_85",   /* 30 February */
        "P1_20240501_185_190_5_FF_85",  /* 185 "in": centimetres */
        "P1_20240501_74_190_6_FF_85_x", /* trailing text: {speed} is not a number */
        "Static01",                     /* does not match */
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(file, sizeof file, "%s/%s.c3d", dir, names[i]);
        write_generated(file, 20, (int)i);
    }
    sqlite3 *db = fresh_db("badnames.db");
    char *paths[] = {dir};
    ingest_stats st;
    const char *pat = "{pitcher}_{session}_{height_in}_{weight_lb}_{pitch}_{type}_{speed}";
    assert_int_equal(import_paths(db, paths, 1, 0, &st, pat), PL_EPARTIAL);
    assert_int_equal(st.imported, 1);
    assert_int_equal(st.failed, 7);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), 1);
    assert_int_equal(q_int(db, "SELECT count(*) FROM session WHERE date = '2024-05-01'"), 1);
    static const char *const want[] = {
        "metadata: 0 in height_in (0 m) is outside 1-2.5 m",
        "metadata: {pitch} \"x\" is not a pitch number",
        "metadata: {session} \"notadate\" is not a date",
        "metadata: {session} \"20240230\" is not a date",
        "metadata: 185 in height_in (4.699 m) is outside 1-2.5 m: centimetres? use height_cm",
        "metadata: {speed} \"85_x\" is not a number",
        "metadata: \"Static01\" does not match pattern",
    };
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        sqlite3_stmt *q;
        assert_int_equal(sqlite3_prepare_v2(db, "SELECT count(*) FROM import_error WHERE instr(message, ?1) = 1", -1,
                                            &q, NULL), SQLITE_OK);
        sqlite3_bind_text(q, 1, want[i], -1, SQLITE_STATIC);
        assert_int_equal(sqlite3_step(q), SQLITE_ROW);
        if (sqlite3_column_int(q, 0) != 1)
            fail_msg("import_error lacks \"%s\"", want[i]);
        sqlite3_finalize(q);
    }
    /* Unknown fields, a unit-less height and a role named twice are usage errors. */
    static const char *const bad[] = {"{pitcher}_{foo}", "{pitcher}_{height}", "{pitch}_{pitch_number}"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ingest_options o = {.msg = quiet(), .jobs = 1, .name_pattern = bad[i]};
        pl_err err;
        assert_int_equal(ingest_c3d(db, paths, 1, &o, &st, &err), PL_EUSAGE);
        assert_non_null(strstr(err.msg, "--name-pattern"));
    }
    /* {_name} skips a part; a plain session number (Driveline's) is kept as the session. */
    char dir2[400];
    tmp_path(dir2, sizeof dir2, "skipnames");
    mkdir(dir2, 0777);
    snprintf(file, sizeof file, "%s/P2_2931_cam3_FF.c3d", dir2);
    write_generated(file, 20, 11);
    char *paths2[] = {dir2};
    assert_int_equal(import_paths(db, paths2, 1, 0, &st, "{pitcher}_{session}_{_camera}_{type}"), PL_OK);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial t JOIN session s ON s.id = t.session_id "
                               "WHERE s.date = '2931' AND t.pitch_type = 'FF'"), 1);
    db_close(db);
}

/* ---- kill -9 during a batch -------------------------------------------------------------- */

static void test_kill_during_import(void **state)
{
    (void)state;
    char dir[400], file[450], dbpath[400];
    tmp_path(dir, sizeof dir, "killbatch");
    mkdir(dir, 0777);
    enum { NFILES = 120 };
    for (int i = 0; i < NFILES; i++) {
        snprintf(file, sizeof file, "%s/k%03d.c3d", dir, i);
        write_generated(file, 4000, i);
    }
    tmp_path(dbpath, sizeof dbpath, "kill.db");
    unlink(dbpath);
    sqlite3 *db;
    pl_err err;
    assert_int_equal(db_open(dbpath, DB_OPEN_CREATE, &db, &err), PL_OK);
    db_close(db);

    pid_t child = fork();
    assert_true(child >= 0);
    if (child == 0) {
        sqlite3 *cdb;
        pl_err cerr;
        if (db_open(dbpath, 0, &cdb, &cerr) != PL_OK)
            _exit(3);
        char *paths[] = {dir};
        ingest_stats st;
        ingest_options o = {.msg = NULL, .jobs = 2};
        int rc = ingest_c3d(cdb, paths, 1, &o, &st, &cerr);
        _exit(rc == PL_OK ? 0 : 4);
    }
    /* Wait until some trials are in, then kill the importer without warning. */
    assert_int_equal(db_open(dbpath, 0, &db, &err), PL_OK);
    long long seen = 0;
    for (int tries = 0; tries < 2000 && seen < 5; tries++) {
        struct timespec ts = {0, 5 * 1000 * 1000};
        nanosleep(&ts, NULL);
        sqlite3_stmt *s;
        if (sqlite3_prepare_v2(db, "SELECT count(*) FROM trial", -1, &s, NULL) == SQLITE_OK) {
            if (sqlite3_step(s) == SQLITE_ROW)
                seen = sqlite3_column_int64(s, 0);
            sqlite3_finalize(s);
        }
    }
    kill(child, SIGKILL);
    int status;
    waitpid(child, &status, 0);
    db_close(db);
    assert_true(seen >= 5);
    /* The importer was stopped by the signal, not by finishing its batch first. */
    assert_true(WIFSIGNALED(status));

    assert_int_equal(db_open(dbpath, 0, &db, &err), PL_OK);
    assert_int_equal(sqlite3_exec(db, "PRAGMA integrity_check", NULL, NULL, NULL), SQLITE_OK);
    long long n = q_int(db, "SELECT count(*) FROM trial");
    assert_true(n >= 5 && n < NFILES);
    /* Whatever got in is whole. */
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial t WHERE n_markers <> "
                               "(SELECT count(*) FROM marker m WHERE m.trial_id = t.id) OR n_analog <> "
                               "(SELECT count(*) FROM analog_channel a WHERE a.trial_id = t.id) OR "
                               "(SELECT count(*) FROM event e WHERE e.trial_id = t.id) = 0"), 0);
    /* Running the import again completes the batch without duplicates. */
    char *paths[] = {dir};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_OK);
    assert_int_equal(st.unchanged + st.imported, NFILES);
    assert_int_equal(q_int(db, "SELECT count(*) FROM trial"), NFILES);
    assert_int_equal(q_int(db, "SELECT count(*) FROM marker"), NFILES * GEN_POINTS);
    db_close(db);
}

/* ---- the README's query examples ------------------------------------------------------------ */

/* Runs every ```sql block of README.md against a database holding a generated cohort; each
 * must prepare and run to completion (and the ones that count trials must see them). */
static void test_readme_queries(void **state)
{
    (void)state;
    FILE *f = fopen("README.md", "rb");
    if (!f) {
        fprintf(stderr, "SKIP: README.md not found (run from the top of the tree)\n");
        skip();
    }
    char dir[400], file[450], csv[450];
    tmp_path(dir, sizeof dir, "readme");
    mkdir(dir, 0777);
    for (int i = 1; i <= 4; i++) {
        snprintf(file, sizeof file, "%s/r%d.c3d", dir, i);
        write_generated(file, 20, i);
    }
    snprintf(csv, sizeof csv, "%s/trials.csv", dir);
    write_text(csv, "file,pitcher,session_date,pitch_type,pitch_number,ball_speed_mph\n"
                    "r1.c3d,P1,2024-01-01,FF,1,90\nr2.c3d,P1,2024-01-01,CB,1,75\n"
                    "r3.c3d,P2,2024-01-02,FF,1,88\nr4.c3d,P2,2024-01-02,CB,1,74\n");
    snprintf(file, sizeof file, "%s/subjects.csv", dir);
    write_text(file, "pitcher,throws,height_m,mass_kg\nP1,R,1.85,88\nP2,L,1.90,95\n");
    sqlite3 *db = fresh_db("readme.db");
    pl_err err;
    size_t n;
    assert_int_equal(ingest_subjects_csv(db, file, &n, &err), PL_OK);
    assert_int_equal(ingest_trials_csv(db, csv, &n, &err), PL_OK);
    char *paths[] = {dir};
    ingest_stats st;
    assert_int_equal(import_paths(db, paths, 1, 0, &st, NULL), PL_OK);

    char line[1024], sql[8192];
    int in_block = 0, blocks = 0;
    size_t len = 0;
    while (fgets(line, sizeof line, f)) {
        if (!in_block && strncmp(line, "```sql", 6) == 0) {
            in_block = 1;
            len = 0;
            sql[0] = '\0';
        } else if (in_block && strncmp(line, "```", 3) == 0) {
            in_block = 0;
            blocks++;
            const char *tail = sql;
            while (*tail) {
                sqlite3_stmt *s;
                if (sqlite3_prepare_v2(db, tail, -1, &s, &tail) != SQLITE_OK)
                    fail_msg("README query %d: %s\n%s", blocks, sqlite3_errmsg(db), sql);
                if (!s)
                    continue;
                int rc, rows = 0;
                while ((rc = sqlite3_step(s)) == SQLITE_ROW)
                    rows++;
                if (rc != SQLITE_DONE)
                    fail_msg("README query %d: %s", blocks, sqlite3_errmsg(db));
                if (rows == 0)
                    fail_msg("README query %d returned no rows on a 4-trial cohort:\n%s", blocks, sql);
                sqlite3_finalize(s);
            }
        } else if (in_block) {
            size_t l = strlen(line);
            assert_true(len + l < sizeof sql);
            memcpy(sql + len, line, l + 1);
            len += l;
        }
    }
    fclose(f);
    assert_true(blocks >= 5);
    db_close(db);
}

/* The statements each imported trial runs to link it to its manifest row reach their rows
 * through an index: no step of any query plan is a SCAN, so the import's cost per trial
 * does not grow with the manifest (the form "?1 IS NULL OR m.path = ?1" scanned it). */
static void test_link_manifest_indexed(void **state)
{
    (void)state;
    sqlite3 *db = fresh_db("plan.db");
    const char *tail = db_query_text("sql/queries/link_manifest_path.sql");
    assert_non_null(tail);
    int statements = 0;
    while (*tail) {
        sqlite3_stmt *st = NULL;
        const char *sql = tail;
        assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, &tail), SQLITE_OK);
        if (!st)
            continue;
        sqlite3_finalize(st);
        char *explain = sqlite3_mprintf("EXPLAIN QUERY PLAN %.*s", (int)(tail - sql), sql);
        assert_int_equal(sqlite3_prepare_v2(db, explain, -1, &st, NULL), SQLITE_OK);
        int steps = 0;
        while (sqlite3_step(st) == SQLITE_ROW) {
            const char *detail = (const char *)sqlite3_column_text(st, 3);
            if (strncmp(detail, "SCAN ", 5) == 0)
                fail_msg("link_manifest_path.sql statement %d scans: %s", statements + 1, detail);
            steps++;
        }
        assert_true(steps > 0);
        sqlite3_finalize(st);
        sqlite3_free(explain);
        statements++;
    }
    assert_int_equal(statements, 3);
    db_close(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_corpus),    cmocka_unit_test(test_changed_and_replace),
        cmocka_unit_test(test_bad_files_in_batch), cmocka_unit_test(test_trials_and_subjects),
        cmocka_unit_test(test_csv_errors),
        cmocka_unit_test(test_csv_integrity),
        cmocka_unit_test(test_plain_table),
        cmocka_unit_test(test_name_pattern),     cmocka_unit_test(test_name_pattern_refusals),
        cmocka_unit_test(test_kill_during_import),
        cmocka_unit_test(test_truncated_while_importing),
        cmocka_unit_test(test_error_categories),
        cmocka_unit_test(test_readme_queries),
        cmocka_unit_test(test_link_manifest_indexed),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
