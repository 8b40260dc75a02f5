/* fit_fit_view.h - the one reader of the stages that fit models to a view (fit.c, fit_curve.c):
 * the columns a formula names, read from a SQL view or table into plain arrays.
 *
 * Contract:
 * - Columns are added by name (fit_view_rows_add; a name added twice is one column, kept in the
 *   order of first addition).  The caller checks that the names exist in the view
 *   (db_column_exists) before fit_view_rows_read: they are quoted into one
 *   SELECT "c1", "c2", ... FROM "view", in the view's own row order.
 * - A row with NULL in any of the columns is dropped and counted in `dropped`; `n` rows are
 *   kept.
 * - A cell stored as INTEGER or REAL is a number; any other (TEXT, BLOB) is text.  A column
 *   with at least one text cell is a text column (is_text): then text[i] is set for every
 *   kept row, its numbers written as R prints them (stats_formula_format_number), and num[i] is the
 *   number where the cell was one, NAN where it was text (num is NULL when no cell was a
 *   number).  A column without text cells is numeric: num[i] for every row, text NULL.
 * - The texts of a column point into that column's pool (one copy per distinct value; the
 *   pool also lists the distinct values, strpool_count / strpool_at) and live until
 *   fit_view_rows_free.
 * - Errors (out of memory, an SQL error while stepping) are returned with a message in err;
 *   the rows read so far stay in vr for fit_view_rows_free.
 *
 * Cost: one value fetch per cell (sqlite3_column_value, then sqlite3_value_* calls, which
 * take no connection mutex: the statement lives only inside fit_view_rows_read, on the caller's
 * thread); a text cell equal to one of the last few distinct texts of its column (a pitch
 * type, the pitcher of the row before) is matched by length and bytes without hashing; the
 * arrays of a large view are allocated in huge pages (stats/bigmem.h). */
#ifndef PITCHLAB_FIT_VIEW_H
#define PITCHLAB_FIT_VIEW_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"
#include "base/strpool.h"

typedef struct fit_view_col {
    char *name;         /* owned copy */
    double *num;        /* n numbers (NAN at text cells), or NULL: see the contract */
    const char **text;  /* n pooled texts of a text column, or NULL for a numeric column */
    strpool *pool;      /* the column's distinct texts, or NULL when it has none */
    int is_text;
} fit_view_col;

typedef struct fit_view_rows {
    size_t n, ncol, dropped;
    fit_view_col *col;
    size_t cap, colcap; /* allocated rows and columns */
} fit_view_rows;

/* An empty reader (the same as zero-initialising it). */
void fit_view_rows_init(fit_view_rows *vr);
/* Adds column name (nothing when already added); -1 when out of memory. */
int fit_view_rows_add(fit_view_rows *vr, const char *name);
/* The index of column name, or vr->ncol when there is none. */
size_t fit_view_rows_find(const fit_view_rows *vr, const char *name);
/* Reads the added columns of every row of view (see the contract); PL_OK or an error. */
int fit_view_rows_read(sqlite3 *db, const char *view, fit_view_rows *vr, pl_err *err);
/* Frees every column and resets vr to empty; accepts an empty reader. */
void fit_view_rows_free(fit_view_rows *vr);

#endif
