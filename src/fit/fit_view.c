/* fit_fit_view.c - see fit_fit_view.h. */
#include "fit/fit_view.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/sbuf.h"
#include "stats/bigmem.h"
#include "stats/formula.h"

void fit_view_rows_init(fit_view_rows *vr) { memset(vr, 0, sizeof *vr); }

void fit_view_rows_free(fit_view_rows *vr)
{
    for (size_t c = 0; c < vr->ncol; c++) {
        free(vr->col[c].name);
        free(vr->col[c].num);
        free((void *)vr->col[c].text);
        strpool_free(vr->col[c].pool);
    }
    free(vr->col);
    fit_view_rows_init(vr);
}

size_t fit_view_rows_find(const fit_view_rows *vr, const char *name)
{
    size_t c = 0;
    while (c < vr->ncol && strcmp(vr->col[c].name, name) != 0)
        c++;
    return c;
}

int fit_view_rows_add(fit_view_rows *vr, const char *name)
{
    if (!name)
        return -1;
    if (fit_view_rows_find(vr, name) < vr->ncol)
        return 0;
    if (vr->ncol == vr->colcap) {
        size_t cap = vr->colcap ? 2 * vr->colcap : 8;
        fit_view_col *col = realloc(vr->col, cap * sizeof *col);
        if (!col)
            return -1;
        vr->col = col;
        vr->colcap = cap;
    }
    size_t len = strlen(name) + 1;
    char *copy = malloc(len);
    if (!copy)
        return -1;
    memcpy(copy, name, len);
    vr->col[vr->ncol++] = (fit_view_col){.name = copy};
    return 0;
}

/* "name" with embedded quotes doubled. */
static void add_quoted(sbuf *b, const char *name)
{
    sbuf_adds(b, "\"");
    for (const char *p = name; *p; p++) {
        if (*p == '"')
            sbuf_adds(b, "\"\"");
        else
            sbuf_add(b, p, 1);
    }
    sbuf_adds(b, "\"");
}

/* Room for twice the rows in every array a column has (a text column holds no numbers
 * until its first numeric cell, a numeric one no text). */
static int grow(fit_view_rows *vr)
{
    size_t cap = vr->cap ? 2 * vr->cap : 4096;
    for (size_t c = 0; c < vr->ncol; c++) {
        fit_view_col *vc = &vr->col[c];
        if (vc->num) {
            double *num = stats_bigmem_realloc(vc->num, vr->cap * sizeof *num, cap * sizeof *num);
            if (!num)
                return -1;
            vc->num = num;
        }
        if (vc->text) {
            const char **text = stats_bigmem_realloc((void *)vc->text, vr->cap * sizeof *text, cap * sizeof *text);
            if (!text)
                return -1;
            vc->text = text;
        }
    }
    vr->cap = cap;
    return 0;
}

/* The texts a column stored last (up to FIT_VIEW_ROWS_RECENT distinct ones, the newest at
 * `at`): a cell with the same bytes as one of them is that pooled string, found without
 * hashing.  A pitch-type column (five values) never reaches the pool's hash after its first
 * rows; a pitcher column (rows of one pitcher together) matches its previous row. */
#define FIT_VIEW_ROWS_RECENT 8

typedef struct last_text {
    const char *s[FIT_VIEW_ROWS_RECENT];
    size_t len[FIT_VIEW_ROWS_RECENT];
    unsigned at, used;
} last_text;

static const char *recent_text(fit_view_col *vc, last_text *last, const char *s, size_t len)
{
    for (unsigned k = 0, j = last->at; k < last->used; k++, j = (j + FIT_VIEW_ROWS_RECENT - 1) % FIT_VIEW_ROWS_RECENT)
        if (last->len[j] == len && memcmp(last->s[j], s, len) == 0)
            return last->s[j];
    if (!vc->pool && !(vc->pool = strpool_alloc()))
        return NULL;
    const char *p = strpool_intern(vc->pool, s, len);
    if (p) {
        last->at = (last->at + 1) % FIT_VIEW_ROWS_RECENT;
        last->s[last->at] = p;
        last->len[last->at] = len;
        if (last->used < FIT_VIEW_ROWS_RECENT)
            last->used++;
    }
    return p;
}

/* Stores the non-NULL cell v of column vc at row i (< cap). */
static int put_cell(fit_view_rows *vr, fit_view_col *vc, last_text *last, sqlite3_value *v, int type, size_t i)
{
    if (type == SQLITE_INTEGER || type == SQLITE_FLOAT) {
        if (!vc->num) {
            /* The first number of the column: its earlier cells were text. */
            if (!(vc->num = stats_bigmem_alloc(vr->cap * sizeof *vc->num)))
                return -1;
            for (size_t k = 0; k < i; k++)
                vc->num[k] = NAN;
        }
        vc->num[i] = sqlite3_value_double(v);
        if (vc->text)
            vc->text[i] = NULL;
        return 0;
    }
    if (!vc->text && !(vc->text = stats_bigmem_calloc(vr->cap, sizeof *vc->text)))
        return -1; /* the first text cell: earlier numeric cells get their labels at the end */
    if (vc->num)
        vc->num[i] = NAN;
    const char *s = (const char *)sqlite3_value_text(v);
    size_t len = s ? (size_t)sqlite3_value_bytes(v) : 0;
    if (!s)
        s = "";
    if (!(vc->text[i] = recent_text(vc, last, s, len)))
        return -1;
    vc->is_text = 1;
    return 0;
}

/* One read in progress. */
typedef struct reading {
    fit_view_rows *vr;
    last_text *last;
    int *type;
    int failed;         /* out of memory inside take_row */
} reading;

/* Stores one row (its ncol values), or counts it dropped when a value is NULL; -1 when out
 * of memory. */
static int take_row(reading *rd, sqlite3_value **val)
{
    fit_view_rows *vr = rd->vr;
    size_t nc = vr->ncol;
    int has_null = 0;
    for (size_t c = 0; c < nc; c++)
        has_null |= (rd->type[c] = sqlite3_value_type(val[c])) == SQLITE_NULL;
    if (has_null) {
        vr->dropped++;
        return 0;
    }
    if (vr->n == vr->cap && grow(vr))
        return -1;
    for (size_t c = 0; c < nc; c++)
        if (put_cell(vr, &vr->col[c], &rd->last[c], val[c], rd->type[c], vr->n))
            return -1;
    vr->n++;
    return 0;
}

/* The SQL function the rows are read through: called by SQLite for every row with the
 * row's values as its arguments, so no sqlite3_column_* call (each takes the connection's
 * mutex) is made per cell.  Returns NULL; out of memory stops the statement. */
static void row_fn(sqlite3_context *ctx, int argc, sqlite3_value **argv)
{
    reading *rd = sqlite3_user_data(ctx);
    if ((size_t)argc != rd->vr->ncol || take_row(rd, argv)) {
        rd->failed = 1;
        sqlite3_result_error_nomem(ctx);
        return;
    }
    sqlite3_result_null(ctx);
}

#define FIT_VIEW_ROWS_FN "pitchlab_view_rows_take"

int fit_view_rows_read(sqlite3 *db, const char *view, fit_view_rows *vr, pl_err *err)
{
    if (!vr->ncol)
        return pl_fail(err, PL_EUSAGE, "%s: no columns to read", view);
    size_t nc = vr->ncol;
    reading rd = {.vr = vr, .last = calloc(nc, sizeof *rd.last), .type = malloc(nc * sizeof *rd.type)};
    /* Through the function when the columns fit in one call (SQLite's limit on arguments,
     * 127 by default); else cell by cell. */
    int by_fn = nc <= (size_t)sqlite3_limit(db, SQLITE_LIMIT_FUNCTION_ARG, -1);
    sbuf q;
    sbuf_init(&q);
    sbuf_adds(&q, by_fn ? "SELECT " FIT_VIEW_ROWS_FN "(" : "SELECT ");
    for (size_t c = 0; c < nc; c++) {
        if (c)
            sbuf_adds(&q, ", ");
        add_quoted(&q, vr->col[c].name);
    }
    sbuf_adds(&q, by_fn ? ") FROM " : " FROM ");
    add_quoted(&q, view);
    int rc = PL_OK;
    sqlite3_value **val = by_fn ? NULL : malloc(nc * sizeof *val);
    if (sbuf_failed(&q) || !rd.last || !rd.type || (!by_fn && !val))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc && by_fn &&
        sqlite3_create_function_v2(db, FIT_VIEW_ROWS_FN, (int)nc, SQLITE_UTF8 | SQLITE_DIRECTONLY, &rd, row_fn, NULL, NULL,
                                   NULL) != SQLITE_OK)
        rc = db_fail(db, "registering the view reader", err);
    sqlite3_stmt *st = NULL;
    if (!rc)
        rc = db_prepare(db, sbuf_str(&q), &st, err);
    sbuf_free(&q);
    int s = SQLITE_DONE;
    while (!rc && (s = sqlite3_step(st)) == SQLITE_ROW) {
        if (by_fn)
            continue;
        for (size_t c = 0; c < nc; c++)
            val[c] = sqlite3_column_value(st, (int)c);
        if (take_row(&rd, val))
            rd.failed = 1;
        if (rd.failed)
            break;
    }
    if (!rc && rd.failed)
        rc = pl_fail(err, PL_ENOMEM, "out of memory reading %s", view);
    else if (!rc && s != SQLITE_DONE)
        rc = db_fail(db, view, err);
    sqlite3_finalize(st);
    if (by_fn)
        sqlite3_create_function_v2(db, FIT_VIEW_ROWS_FN, (int)nc, SQLITE_UTF8, NULL, NULL, NULL, NULL, NULL);
    free(val);
    free(rd.type);
    free(rd.last);
    if (rc)
        return rc;
    /* A column with any text is categorical as a whole; its numbers (if it has any) become
     * labels as R writes them. */
    for (size_t c = 0; c < nc; c++) {
        fit_view_col *vc = &vr->col[c];
        for (size_t i = 0; vc->is_text && vc->num && i < vr->n; i++)
            if (!vc->text[i]) {
                char buf[40];
                stats_formula_format_number(vc->num[i], buf, sizeof buf);
                if (!(vc->text[i] = strpool_intern(vc->pool, buf, strlen(buf))))
                    return pl_fail(err, PL_ENOMEM, "out of memory");
            }
    }
    return PL_OK;
}
