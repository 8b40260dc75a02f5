/* ingest_int.h - internals shared by the import stage's files (not a public contract).
 *
 * trial_rec.c turns one C3D file into a trial_rec: every row the database will hold for
 * the trial, already converted (metres, float32 BLOBs, JSON for parameters).  It runs in
 * worker threads and knows nothing of SQLite.  ingest_write.c stores a trial_rec in one
 * transaction and links it to its pitcher and session. */
#ifndef PITCHLAB_INGEST_INT_H
#define PITCHLAB_INGEST_INT_H
#include <sqlite3.h>
#include <stddef.h>
#include <stdint.h>

#include "base/blob.h"
#include "base/err.h"
#include "c3d.h"
#include "ingest/ingest.h"
#include "names.h"
#include "quantity.h"
#include "base/shard.h"

enum ingest_trial_rec_status { INGEST_TRIAL_REC_NEW = 0, INGEST_TRIAL_REC_UNCHANGED, INGEST_TRIAL_REC_FAILED };

typedef struct ingest_trial_rec_marker {
    char *label, *subject, *bare_label, *description;
    const char *model_name;   /* static text of the built-in map, or NULL */
    const char *kind;         /* c3d_point_kind_name */
    size_t n_valid;
    float *samples;           /* frames x 4: x, y, z, residual (stored as blob.h says) */
    uint8_t *cameras;         /* frames */
    unsigned char *blob, *cameras_blob; /* both encoded (ingest_trial_rec_encode), or NULL */
    size_t blob_len, cameras_blob_len;
} ingest_trial_rec_marker;

typedef struct ingest_trial_rec_analog {
    char *label, *description, *units;
    double rate, scale, offset, gen_scale;
    size_t n_samples;
    float *samples;
    unsigned char *blob;      /* samples encoded (ingest_trial_rec_encode), or NULL */
    size_t blob_len;
} ingest_trial_rec_analog;

typedef struct ingest_trial_rec_event {
    char *label, *context;
    double time;
    long long frame;          /* 0-based within the trial, -1 when outside it */
    const char *source;       /* "header" or "EVENT" */
} ingest_trial_rec_event;

typedef struct ingest_trial_rec_plate {
    int type;
    char *corners, *origin, *channels, *cal_matrix; /* JSON; cal_matrix may be NULL */
} ingest_trial_rec_plate;

typedef struct ingest_trial_rec_param {
    char *group, *name, *dims, *value, *description;
    int type, locked;
} ingest_trial_rec_param;

/* One segment pose series (C3D ROTATION data), as 013_poses.sql stores it. */
typedef struct ingest_trial_rec_pose {
    char *label;
    size_t ratio, n_valid;
    float *samples;           /* frames x 13: x, y, z axes, origin (m), reliability */
    unsigned char *blob;      /* samples encoded (ingest_trial_rec_encode), or NULL */
    size_t blob_len;
} ingest_trial_rec_pose;

/* Fields a --name-pattern took from the file name (NULL/NaN/0 when absent). */
typedef struct ingest_trial_rec_naming {
    char *pitcher, *session, *pitch_type, *kind;
    long long pitch_number;   /* 0 when absent */
    int session_is_date;      /* session is an ISO 8601 date (not a session number) */
    double ball_speed_mps, height_m, mass_kg; /* NaN when absent */
} ingest_trial_rec_naming;

typedef struct ingest_trial_rec {
    int status;               /* enum ingest_trial_rec_status */
    char *path;
    uint64_t bytes;
    char hash[33];
    char error[512];          /* one line, for INGEST_TRIAL_REC_FAILED */
    long long error_offset;   /* byte offset of the problem, -1 when none */
    const char *error_category; /* INGEST_ERR_* (ingest.h) of a FAILED record */

    double point_rate, analog_rate;
    size_t frames;
    long long first_frame;
    char *point_units;
    char *warnings;           /* the reader's warnings joined by "; ", or NULL */
    char *damage;             /* the data-losing ones alone (c3d.h), or NULL: nothing lost */
    long long damage_offset;  /* byte offset of the first data-losing warning, -1 when none */
    size_t notes[INGEST_NOTE_KINDS]; /* warnings that lose nothing, by c3d_warning_code
                                         * (index 0: those beyond the reader's cap) */
    const char *kind_from_name; /* model/static/rom by the file-name rule, or NULL */

    size_t n_markers, n_analog, n_events, n_plates, n_params;
    ingest_trial_rec_marker *markers;
    ingest_trial_rec_analog *analog;
    ingest_trial_rec_event *events;
    ingest_trial_rec_plate *plates;
    ingest_trial_rec_param *params;
    ingest_trial_rec_naming naming;
    size_t n_poses;
    ingest_trial_rec_pose *poses;
} ingest_trial_rec;

/* Reads, hashes and (unless the hash equals known_hash, "" for a new path) decodes the file
 * at path.  Returns NULL only when memory runs out before a record exists; otherwise the
 * record says NEW, UNCHANGED or FAILED (with error and offset).  Marker model names come
 * from map (NULL: none); pattern (NULL: none) gives the file-name fields.  Both are only
 * read, so threads share them.  A pattern's fields are range-checked against ranges (NULL:
 * not checked); a mismatch or a rejected field fails the record with "metadata: ...". */
ingest_trial_rec *ingest_trial_rec_decode(const char *path, const char *known_hash, const names_map *map,
                            const names_pattern *pattern, const qty_ranges *ranges);

/* As ingest_trial_rec_decode over the bytes of src (importers/c3d.h) standing for the file at
 * path: hashed in blocks, then decoded and converted (unless the hash equals known_hash, NULL
 * or "" for none).  A source that turns out shorter than its size (the file was truncated
 * while it was read) fails the record with the reader's error, naming the byte offset. */
ingest_trial_rec *ingest_trial_rec_from_source(const char *path, const c3d_source *src, const char *known_hash,
                                               const names_map *map, const names_pattern *pattern,
                                               const qty_ranges *ranges);

/* As ingest_trial_rec_decode over the len bytes at buf (borrowed) standing for the file at path:
 * the decode and conversion alone, for tests and the fuzzer.  A pattern's fields are
 * checked against ranges (NULL: not range-checked); a file name that does not match, or a
 * field that is not what it says, makes the record FAILED with a "metadata: ..." error. */
ingest_trial_rec *ingest_trial_rec_from_mem(const char *path, const unsigned char *buf, size_t len, const names_map *map,
                              const names_pattern *pattern, const qty_ranges *ranges);

/* 0 when every placeholder of p is one trial_rec understands (pitcher, session, ...; see
 * `pitchlab help import`; {_name} skips a part), each role at most once; else -1 with a
 * one-line message in msg (n bytes). */
int ingest_trial_rec_check_pattern(const names_pattern *p, char *msg, size_t n);

/* As ingest_trial_rec_decode for a TRC marker file (importers/trc.h): markers converted from the
 * file's Units to metres, residual 0 for present samples, no analog, events or parameters.
 * A file the TRC reader refuses is FAILED with "line L, column C: what". */
ingest_trial_rec *ingest_trial_rec_decode_trc(const char *path, const char *known_hash, const names_map *map,
                                const names_pattern *pattern, const qty_ranges *ranges);

/* Encodes a NEW record's series into the BLOBs the writer stores (blob.h: markers, camera
 * masks, analog channels, segment poses) and frees each decoded array as its BLOB is made,
 * so the encoding runs in the worker threads and not in the one writer; cx is the worker's
 * codec context (blob.h; NULL: one per BLOB).  0, or -1 when
 * memory ran out: the series not yet encoded keep their arrays, and the writer encodes them. */
int ingest_trial_rec_encode(ingest_trial_rec *r, blob_ctx *cx);

/* Frees a record; accepts NULL. */
void ingest_trial_rec_free(ingest_trial_rec *r);

/* The pitcher code that `pattern` reads from the file name of `path` (malloc'd), or NULL
 * when there is no pattern, no match or no pitcher placeholder. */
char *ingest_trial_rec_name_pitcher(const names_pattern *pattern, const char *path);

/* Keeps, of the n sorted absolute paths in paths[], those of shard s (shard.h): a file's
 * pitcher is what `pattern` reads from its name, else the trial manifest's pitcher_code for
 * its path; a file with neither is in no shard.  The others are freed; *n and *outside are
 * updated. */
int ingest_shard_files(sqlite3 *db, const shard_spec *s, const names_pattern *pattern, char **paths, size_t *n,
                       size_t *outside, pl_err *err) __attribute__((warn_unused_result));

/* The writer: prepared statements reused over a batch. */
#define INGEST_WRITER_LINK_MAX 8
typedef struct ingest_writer {
    sqlite3 *db;
    sqlite3_stmt *del_trial, *ins_trial, *ins_marker, *ins_analog, *ins_event, *ins_plate, *ins_param,
        *ins_manifest;
    sqlite3_stmt *ins_pose;
    /* link_manifest_path.sql's statements, prepared once (each trial runs them all) */
    sqlite3_stmt *link[INGEST_WRITER_LINK_MAX];
    size_t n_link;
    char version[64];
} ingest_writer;

int ingest_writer_open(sqlite3 *db, ingest_writer *w, pl_err *err) __attribute__((warn_unused_result));
void ingest_writer_close(ingest_writer *w);

/* Stores r in one transaction (replacing trial old_id when it is not 0) and links it to its
 * manifest row.  On failure nothing of r remains in the database. */
int ingest_writer_store(ingest_writer *w, const ingest_trial_rec *r, long long old_id, pl_err *err)
    __attribute__((warn_unused_result));

/* Links every trial whose path has a trial_manifest row to its pitcher and session
 * (creating them), inside the caller's transaction.  path NULL = all trials. */
int ingest_link_manifest(sqlite3 *db, const char *path, pl_err *err) __attribute__((warn_unused_result));

/* The plausibility ranges of model_param (plausible_<quantity>_min / _max) into *rg;
 * PL_EDATA naming the parameter when one is missing or not a number. */
int ingest_load_ranges(sqlite3 *db, qty_ranges *rg, pl_err *err) __attribute__((warn_unused_result));

#endif
