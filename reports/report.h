/* report.h - `pitchlab report`: the tables and figures a pitching paper needs, written as
 * report.md, one CSV per table, a self-contained report.html (figures inline as SVG) and
 * PNG + PDF figures (issue 6; dissertation sections 5.3-5.4).
 *
 * The report is declarative.  Every reports/NN_name.sql compiled into the binary is one
 * table: header comment lines name it and, where the table is a model fit, the fits to run
 * first; the rest of the file creates the view `report_<name>` whose rows are the table:
 *
 *   -- title: Table 4. Peak GH internal-rotation moment by pitch type
 *   -- note: free text printed under the table (several lines allowed)
 *   -- fit: LABEL | VIEW | FORMULA        (zero or more; stored under fit.label = LABEL)
 *   -- compare: LABEL | VIEW | OUTCOME | BY | GROUP   (a pitch-type comparison, likewise)
 *   DROP VIEW IF EXISTS report_name;
 *   CREATE VIEW report_name AS SELECT ...;
 *
 * Columns named X_mean followed by X_sd print as "mean +/- SD"; columns named p or ending
 * in _p print as p values.  Figures come from the view report_curve (figure, title, ylabel,
 * series, pct, mean, sd) and report_curve_mark (figure, series, label, pct), defined in
 * reports/90_figures.sql.  Adding a table is adding a file.
 *
 * A stage module: it reads the database, runs fits through the fit stage, and writes files.
 * Text from the data (pitcher codes, labels) is escaped in HTML and quoted in CSV. */
#ifndef PITCHLAB_REPORT_H
#define PITCHLAB_REPORT_H
#include <sqlite3.h>
#include <stdio.h>

#include "err.h"

typedef struct report_options {
    const char *out_dir;   /* created when missing */
    FILE *msg;             /* progress and per-table problems (stderr) */
    int progress;          /* progress bar on msg when it is a terminal */
    FILE *echo;            /* when not NULL, the main tables are also printed here as text */
} report_options;

typedef struct report_stats {
    int tables, tables_empty, figures, fits;
} report_stats;

/* Writes the report of the database into o->out_dir.  A table whose view fails, or whose
 * fit cannot be made (too little data), is reported on o->msg and written as a note, not
 * an error: the rest of the report is still useful.  Returns PL_OK, or an error when the
 * folder or a file cannot be written. */
int report_write(sqlite3 *db, const report_options *o, report_stats *st, pl_err *err)
    __attribute__((warn_unused_result));

/* The HTML text of s with & < > " ' escaped, appended to out (for tests and callers). */
struct sbuf;
void report_html_escape(struct sbuf *out, const char *s);

#endif
