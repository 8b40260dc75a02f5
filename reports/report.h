/* report.h - `pitchlab report`: the tables and figures a pitching paper needs, written as
 * report.md, one CSV per table, a self-contained report.html (figures inline, a table of
 * contents, printable), report.pdf printed from it, and PNG + PDF + SVG figures
 * (dissertation sections 5.3-5.4).
 *
 * The report only reads.  Its fits are a study plan run beforehand (`pitchlab fit --plan`,
 * fit_plan.h); every view a report file defines is made a TEMP view of this connection, and
 * while the report runs an authorizer refuses any change to the main database, so the
 * database file is the same before and after.  A table whose plan step has no result says
 * which step to run.
 *
 * The report is declarative.  Every reports/NN_name.sql compiled into the binary is read in
 * order; its comment header says what it is:
 *
 *   -- title: Table 4. ...           a table: the rows of view report_<name>
 *   -- figure: Joint angles ...      a figure: the curves of view report_<name>
 *   (neither)                        a helper: views other files use (names, statistics)
 *   -- note: text                    printed under the table (several lines join)
 *   -- caption: text                 a figure's caption, before the generated part
 *   -- unit: N m                     the unit of every value of a compare table (headers)
 *   -- empty: COMMAND                the command that fills the table, printed when it is empty
 *   -- marks: VIEW                   a figure's event marks: series, label, pct
 *   -- layout: compare               the comparison layout below
 *   -- once: VIEW                    a view several later files read, evaluated once into a
 *                                    temporary table when this file has run (fit_plan.h's
 *                                    fit_plan_materialize; the view again after the report)
 *   -- fit: / -- compare:            plan steps (fit_plan.h), run by `pitchlab fit --plan`
 *
 * A plain table prints each view row; its column names are looked up in report_name
 * (reports/00_names.sql: label and unit), X_mean followed by X_sd prints as "mean ± SD",
 * columns p, p_adj and *_p as p values, text cells that are names in report_name as their
 * labels.  A compare table's view has the columns quantity, level, level_ord, n, n_groups,
 * mean, sd (a level row: one pitch type of one quantity) and contrast ('A - B'), estimate,
 * lower, upper, p, p_adj (a pair row); it prints one row per quantity with a column block per
 * level (mean ± SD, n (pitchers)) in level_ord order and, below it, every pair of its levels
 * in that order (left minus right: a stored 'B - A' is turned round), estimate, 95 % CI, p
 * unadjusted and adjusted.  A figure's view has the columns panel, ylabel, series, pct,
 * mean, sd, pitchers, pitches; each panel (first-appearance order) is a plot on one page
 * with the legend in its own cell.  Numbers: 3 significant digits (mean and SD at the
 * decimals of the larger), counts whole, p as "< 0.001" or 3 decimals.  Caps, each reported
 * in the report when reached: 16 levels of a compare table, 12 panels and 8 series a figure.
 *
 * Text from the data (pitcher codes, labels) is escaped in HTML and Markdown and quoted in
 * CSV (CSV keeps it raw otherwise). */
#ifndef PITCHLAB_REPORT_H
#define PITCHLAB_REPORT_H
#include <sqlite3.h>
#include <stdio.h>

#include "base/err.h"

typedef struct report_options {
    const char *out_dir;   /* created when missing */
    FILE *msg;             /* progress and per-table problems (stderr) */
    int progress;          /* progress bar on msg when it is a terminal */
    FILE *echo;            /* when not NULL, the main tables are also printed here as text */
    int no_pdf;            /* 1: do not print report.pdf */
} report_options;

typedef struct report_stats {
    int tables, tables_empty, figures, fits;   /* fits: plan steps with a stored result */
    int pdf;                                   /* 1 when report.pdf was written */
} report_stats;

/* Writes the report of the database into o->out_dir, changing nothing in the database.  A
 * table whose view fails or whose plan step has no result is reported on o->msg and written
 * as a note, not an error: the rest of the report is still useful.  report.pdf is printed
 * by headless Chromium (pdf.h); without it the report says so on o->msg and the rest is
 * written.  Returns PL_OK, or an error when the folder or a file cannot be written. */
int report_write(sqlite3 *db, const report_options *o, report_stats *st, pl_err *err)
    __attribute__((warn_unused_result));

/* The HTML text of s with & < > " ' escaped, appended to out (for tests and callers). */
struct sbuf;
void report_html_escape(struct sbuf *out, const char *s);
/* s as Markdown text: inline HTML (< > &) as entities, Markdown's markup characters
 * (\ ` * _ [ ] | #) backslash-escaped, line breaks as spaces. */
void report_md_escape(struct sbuf *out, const char *s);
/* s as one quoted CSV field (quotes doubled); the text is otherwise raw. */
void report_csv_field(struct sbuf *out, const char *s);

/* The formatter of every table: report_decimals is the number of decimals that gives v
 * three significant digits (0 from 100 up, at most 6); report_format_number prints v so,
 * report_format_p as "< 0.001" or three decimals, report_format_mean_sd as "m ± s" both at
 * the decimals of the larger magnitude.  Non-finite values print "-". */
int report_decimals(double v);
void report_format_number(char *buf, size_t n, double v);
void report_format_p(char *buf, size_t n, double p);
void report_format_mean_sd(char *buf, size_t n, double mean, double sd);

#endif
