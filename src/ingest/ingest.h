/* ingest.h - the import stage: C3D files and the lab's CSV files into the database.
 *
 * ARCHITECTURE.md, "src/ingest": decoding happens in the leaf readers (importers/), in
 * parallel worker threads for C3D; one writer (the calling thread) stores each trial in its
 * own transaction, so a trial is in the database whole or not at all, even when the process
 * is killed.  A bad file or row is recorded in import_error, reported on the message stream
 * and skipped; the rest import and the call returns PL_EPARTIAL.  A C3D file that decodes
 * but loses data (a data section cut short, parameter records and with them labels lost:
 * the reader's data-losing warnings) is such a bad file unless ingest_options.accept_damaged,
 * which imports what is complete, says so per file and stores what was lost in trial.damage. */
#ifndef PITCHLAB_INGEST_H
#define PITCHLAB_INGEST_H
#include <sqlite3.h>
#include <stdio.h>

#include "base/err.h"
#include "base/shard.h"

/* Warning kinds counted in ingest_stats.notes (the C3D reader's c3d_warning_code values;
 * index 0 counts warnings beyond the reader's cap, whose kind is not kept). */
#define INGEST_NOTE_KINDS 16

typedef struct ingest_options {
    int replace;               /* replace a trial whose file changed under the same path */
    int accept_damaged;        /* import the complete part of a file that lost data (else
                                * such a file is refused into import_error) */
    const char *name_pattern;  /* file-name pattern (importers/names.h), or NULL */
    int jobs;                  /* parser threads; 0 = one per core */
    FILE *msg;                 /* where per-file problems are reported (stderr) */
    int progress;              /* draw a progress bar on msg when it is a terminal */
    shard_spec shard;          /* import only this partition (shard.h); n = 0: everything */
    int trc;                   /* the files are TRC marker files (importers/trc.h), not C3D */
} ingest_options;

typedef struct ingest_stats {
    size_t files;              /* files found */
    size_t imported;           /* new trials */
    size_t replaced;           /* trials replaced (--replace) */
    size_t unchanged;          /* same path, same content: nothing done */
    size_t changed;            /* same path, new content, not replaced (no --replace) */
    size_t failed;             /* rejected, recorded in import_error */
    size_t damaged;            /* of failed: refused because data was lost (c3d.h) */
    size_t accepted_damaged;   /* of imported/replaced: lost data, kept with accept_damaged */
    size_t notes[INGEST_NOTE_KINDS]; /* warnings that lose nothing, by kind, over the batch */
    size_t outside_shard;      /* --shard: files of other shards, or of no known pitcher; not read */
    unsigned long long bytes;  /* bytes read */
    double parse_seconds;      /* summed over workers: reading, hashing, decoding */
} ingest_stats;

/* Imports the C3D files named by paths (files, or directories searched recursively for
 * *.c3d in any case).  Returns PL_OK when every file was imported or unchanged, PL_EPARTIAL
 * when some failed or changed (each reported on o->msg), another code when the batch could
 * not run at all. */
int ingest_c3d(sqlite3 *db, char *const *paths, int npaths, const ingest_options *o, ingest_stats *st,
               pl_err *err) __attribute__((warn_unused_result));
/* With o->trc set, ingest_c3d takes TRC files instead (directories searched for *.trc), through
 * the same workers, writer, content hash and marker map: markers in the file's Units, no
 * analog, events or parameters. */

/* Imports a trials CSV (see `pitchlab help import`): rows become trial_manifest entries
 * keyed by absolute path; trials already imported are linked to their pitcher and session
 * at once, later ones when they arrive.  The file is imported whole or not at all; *nrows
 * receives the number of rows. */
int ingest_trials_csv(sqlite3 *db, const char *path, size_t *nrows, pl_err *err) __attribute__((warn_unused_result));

/* Imports a subjects CSV: pitchers and their anthropometrics (units from column names). */
int ingest_subjects_csv(sqlite3 *db, const char *path, size_t *nrows, pl_err *err) __attribute__((warn_unused_result));

/* As ingest_trials_csv and ingest_subjects_csv, keeping only the rows of shard (shard.h: a
 * trials row by its pitcher, or its file's absolute path when it names none; a subjects row
 * by its pitcher); NULL keeps all.  *nrows counts the rows kept. */
int ingest_trials_csv_shard(sqlite3 *db, const char *path, const shard_spec *shard, size_t *nrows, pl_err *err)
    __attribute__((warn_unused_result));
int ingest_subjects_csv_shard(sqlite3 *db, const char *path, const shard_spec *shard, size_t *nrows, pl_err *err)
    __attribute__((warn_unused_result));

/* As ingest_trials_csv_shard and ingest_subjects_csv_shard, and when a file has more than
 * one problem each is listed on msg (one line, "FILE:LINE:COL: what"; msg NULL: joined in
 * err) and err sums them up.  Every row is checked, also those of other shards, and every
 * problem of the file is reported, not only the first (up to 100 listed, the rest counted);
 * a file with any problem is not imported at all, and each problem is a row of
 * import_error.  Values are checked against the plausibility ranges in model_param
 * (plausible_*), dates must be ISO 8601 days that exist, a row key may not repeat (trials:
 * the file; subjects: pitcher and measured_on), a trials.csv file must exist and a pitch row
 * needs its pitch_type. */
int ingest_trials_csv_to(sqlite3 *db, const char *path, const shard_spec *shard, FILE *msg, size_t *nrows,
                         pl_err *err) __attribute__((warn_unused_result));
int ingest_subjects_csv_to(sqlite3 *db, const char *path, const shard_spec *shard, FILE *msg, size_t *nrows,
                           pl_err *err)
    __attribute__((warn_unused_result));

/* Imports a marker map CSV under map_name (default: the file's base name). */
int ingest_markers_csv(sqlite3 *db, const char *path, const char *map_name, size_t *nrows,
                       pl_err *err) __attribute__((warn_unused_result));

/* Imports any CSV into a new plain table `table` (header row = column names; numbers stored
 * as numbers, empty cells as NULL).  An existing table of that name is an error. */
int ingest_table_csv(sqlite3 *db, const char *table, const char *path, size_t *nrows,
                     pl_err *err) __attribute__((warn_unused_result));

/* The categories of import_error (schema/019_import_error_category.sql says what each
 * one covers). */
#define INGEST_ERR_DAMAGED "damaged"
#define INGEST_ERR_FORMAT "format"
#define INGEST_ERR_IO "io"
#define INGEST_ERR_METADATA "metadata"
#define INGEST_ERR_CSV "csv"
#define INGEST_ERR_DUPLICATE "duplicate"

/* Records a rejected input in import_error with its category (one of INGEST_ERR_*); its own
 * transaction unless the caller's is open; best effort. */
void ingest_record_error(sqlite3 *db, const char *file, const char *category, long long offset, long line, long field,
                         const char *message);

#endif
