/* fit_plan.h - a study plan: the model fits a report needs, run once and stored under their
 * labels, so that the report only reads results (MODEL.md 9).
 *
 * A plan is SQL text whose comment header names the fits:
 *
 *   -- fit: LABEL | VIEW | FORMULA                        (fit_run, stored with fit.label LABEL)
 *   -- compare: LABEL | VIEW | OUTCOME | BY | GROUP       (fit_compare, likewise)
 *
 * The report's plan is every compiled-in reports/NN_name.sql; a plan file has the same
 * syntax.  The rest of a plan text (views the fits read) is run first with every CREATE VIEW
 * made a TEMP view, so a plan never changes the database's schema: only the fit tables gain
 * rows.  Running a step replaces the earlier fits stored under its label (one result per
 * label), after the new one is stored, so a failed step leaves the old result in place.
 *
 * A stage module: it uses the database through fit.h and db.h, and prints nothing itself. */
#ifndef PITCHLAB_FIT_PLAN_H
#define PITCHLAB_FIT_PLAN_H
#include <sqlite3.h>
#include <stdio.h>

#include "base/err.h"

#define FIT_PLAN_MAX_STEPS 256

typedef struct fit_plan_step {
    int compare;                 /* 0: fit LABEL | VIEW | FORMULA; 1: compare ... */
    char label[64], view[64], formula[512], outcome[64], by[64], group[64];
    char source[128];            /* the file that names it ("reports/40_peak_ir.sql") */
} fit_plan_step;

/* Parses the `-- fit:` and `-- compare:` lines of text (from file `source`) and appends them
 * to steps (*n of them, at most cap).  PL_EMALFORMED naming the source and line for a header
 * with the wrong number of fields or a step beyond cap. */
int fit_plan_parse(const char *text, const char *source, fit_plan_step *steps, size_t cap, size_t *n, pl_err *err)
    __attribute__((warn_unused_result));

/* The steps of the report's plan (every compiled-in reports/ file) into steps. */
int fit_plan_builtin(fit_plan_step *steps, size_t cap, size_t *n, pl_err *err) __attribute__((warn_unused_result));

/* Runs SQL text (several statements) with every "CREATE VIEW" made "CREATE TEMP VIEW" and
 * every "DROP VIEW IF EXISTS name" made to drop temp.name, so that views a plan or a report
 * defines live on this connection only.  PL_EDB naming `what` on failure. */
int fit_plan_exec_temp(sqlite3 *db, const char *sql, const char *what, pl_err *err)
    __attribute__((warn_unused_result));

/* Is `name` a table or view of the main or the temp schema (1), else 0. */
int fit_plan_relation_exists(sqlite3 *db, const char *name);

/* Evaluates the view `name` (of the main or the temp schema) once into a temporary table of
 * the same name, which the following queries of this connection read instead of the view.
 * Returns 1 when it did: fit_plan_unmaterialize(db, name, *temp_view_sql) then restores the
 * view (*temp_view_sql: a temp view's CREATE text, else NULL).  Returns 0 (and nothing
 * changes) when name is no view, a main view already shadowed in the temp schema, or the
 * view could not be evaluated: its readers then evaluate the view, and report its error. */
int fit_plan_materialize(sqlite3 *db, const char *name, char **temp_view_sql);

/* Drops the table fit_plan_materialize made and re-creates the temp view from its text
 * (which it frees); PL_EDB when either fails. */
int fit_plan_unmaterialize(sqlite3 *db, const char *name, char *temp_view_sql);

typedef struct fit_plan_stats {
    size_t run, failed, skipped;
} fit_plan_stats;

/* Runs the steps (only the one labelled `only` when it is not NULL: PL_ENOTFOUND when no
 * step has that label).  Each view the steps read is evaluated once per run and connection;
 * when db is a file without an open transaction, a second connection to it in a thread
 * computes the steps over views of the database itself (not the plan's temp views) and
 * then, with the plan's views made on it too, takes steps over them from the front while db
 * takes them from the back.  Every result is stored afterwards on db in the plan's order,
 * so the fit ids follow the steps whichever connection computed them.  A step that cannot be fitted (too
 * little data, a missing column) is reported on msg (when not NULL, in the plan's order) with
 * its label and reason and counted as failed; the others still run.  Returns PL_OK,
 * PL_EPARTIAL when a step failed, or an error of the database. */
int fit_plan_run(sqlite3 *db, const fit_plan_step *steps, size_t n, const char *only, FILE *msg,
                 fit_plan_stats *st, pl_err *err) __attribute__((warn_unused_result));

/* Runs the SQL of the plan's sources so that the views they define exist on db: the
 * compiled-in reports/ files when `file_text` is NULL, else that text.  Used by
 * fit_plan_run's callers before fitting. */
int fit_plan_prepare(sqlite3 *db, const char *file_text, const char *file_name, pl_err *err)
    __attribute__((warn_unused_result));

#endif
