/* view_rows.c - see view_rows.h. */
#include "fit/view_rows.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/db.h"
#include "base/sbuf.h"
#include "stats/bigmem.h"
#include "stats/formula.h"

void view_rows_init(view_rows *vr) { memset(vr, 0, sizeof *vr); }

void view_rows_free(view_rows *vr)
{
    for (size_t c = 0; c < vr->ncol; c++) {
        free(vr->col[c].name);
        free(vr->col[c].num);
        free((void *)vr->col[c].text);
        strpool_free(vr->col[c].pool);
    }
    free(vr->col);
    view_rows_init(vr);
}

size_t view_rows_find(const view_rows *vr, const char *name)
{
    size_t c = 0;
    while (c < vr->ncol && strcmp(vr->col[c].name, name) != 0)
        c++;
    return c;
}

int view_rows_add(view_rows *vr, const char *name)
{
    if (!name)
        return -1;
    if (view_rows_find(vr, name) < vr->ncol)
        return 0;
    if (vr->ncol == vr->colcap) {
        size_t cap = vr->colcap ? 2 * vr->colcap : 8;
        view_col *col = realloc(vr->col, cap * sizeof *col);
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
    vr->col[vr->ncol++] = (view_col){.name = copy};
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
static int grow(view_rows *vr)
{
    size_t cap = vr->cap ? 2 * vr->cap : 4096;
    for (size_t c = 0; c < vr->ncol; c++) {
        view_col *vc = &vr->col[c];
        if (vc->num) {
            double *num = bigmem_realloc(vc->num, vr->cap * sizeof *num, cap * sizeof *num);
            if (!num)
                return -1;
            vc->num = num;
        }
        if (vc->text) {
            const char **text = bigmem_realloc((void *)vc->text, vr->cap * sizeof *text, cap * sizeof *text);
            if (!text)
                return -1;
            vc->text = text;
        }
    }
    vr->cap = cap;
    return 0;
}

/* The last text stored in a column: a cell with the same bytes is the same pooled string. */
typedef struct last_text {
    const char *s;
    size_t len;
} last_text;

/* Stores the non-NULL cell v of column vc at row i (< cap). */
static int put_cell(view_rows *vr, view_col *vc, last_text *last, sqlite3_value *v, int type, size_t i)
{
    if (type == SQLITE_INTEGER || type == SQLITE_FLOAT) {
        if (!vc->num) {
            /* The first number of the column: its earlier cells were text. */
            if (!(vc->num = bigmem_alloc(vr->cap * sizeof *vc->num)))
                return -1;
            for (size_t k = 0; k < i; k++)
                vc->num[k] = NAN;
        }
        vc->num[i] = sqlite3_value_double(v);
        if (vc->text)
            vc->text[i] = NULL;
        return 0;
    }
    if (!vc->text && !(vc->text = bigmem_calloc(vr->cap, sizeof *vc->text)))
        return -1; /* the first text cell: earlier numeric cells get their labels at the end */
    if (vc->num)
        vc->num[i] = NAN;
    const char *s = (const char *)sqlite3_value_text(v);
    size_t len = s ? (size_t)sqlite3_value_bytes(v) : 0;
    if (!s)
        s = "";
    if (!(last->s && last->len == len && memcmp(last->s, s, len) == 0)) {
        if ((!vc->pool && !(vc->pool = strpool_alloc())) || !(last->s = strpool_intern(vc->pool, s, len)))
            return -1;
        last->len = len;
    }
    vc->text[i] = last->s;
    vc->is_text = 1;
    return 0;
}

int view_rows_read(sqlite3 *db, const char *view, view_rows *vr, pl_err *err)
{
    if (!vr->ncol)
        return pl_fail(err, PL_EUSAGE, "%s: no columns to read", view);
    sbuf q;
    sbuf_init(&q);
    sbuf_adds(&q, "SELECT ");
    for (size_t c = 0; c < vr->ncol; c++) {
        if (c)
            sbuf_adds(&q, ", ");
        add_quoted(&q, vr->col[c].name);
    }
    sbuf_adds(&q, " FROM ");
    add_quoted(&q, view);
    if (sbuf_failed(&q)) {
        sbuf_free(&q);
        return pl_fail(err, PL_ENOMEM, "out of memory");
    }
    sqlite3_stmt *st;
    int rc = db_prepare(db, sbuf_str(&q), &st, err);
    sbuf_free(&q);
    if (rc)
        return rc;
    size_t nc = vr->ncol;
    sqlite3_value **val = malloc(nc * sizeof *val);
    int *type = malloc(nc * sizeof *type);
    last_text *last = calloc(nc, sizeof *last);
    int s = SQLITE_DONE;
    if (!val || !type || !last)
        rc = pl_fail(err, PL_ENOMEM, "out of memory reading %s", view);
    while (!rc && (s = sqlite3_step(st)) == SQLITE_ROW) {
        int has_null = 0;
        for (size_t c = 0; c < nc; c++) {
            val[c] = sqlite3_column_value(st, (int)c);
            has_null |= (type[c] = sqlite3_value_type(val[c])) == SQLITE_NULL;
        }
        if (has_null) {
            vr->dropped++;
            continue;
        }
        if (vr->n == vr->cap && grow(vr)) {
            rc = pl_fail(err, PL_ENOMEM, "out of memory reading %s", view);
            break;
        }
        for (size_t c = 0; !rc && c < nc; c++)
            if (put_cell(vr, &vr->col[c], &last[c], val[c], type[c], vr->n))
                rc = pl_fail(err, PL_ENOMEM, "out of memory reading %s", view);
        if (!rc)
            vr->n++;
    }
    if (!rc && s != SQLITE_DONE)
        rc = db_fail(db, view, err);
    free(val);
    free(type);
    free(last);
    sqlite3_finalize(st);
    if (rc)
        return rc;
    /* A column with any text is categorical as a whole; its numbers (if it has any) become
     * labels as R writes them. */
    for (size_t c = 0; c < nc; c++) {
        view_col *vc = &vr->col[c];
        for (size_t i = 0; vc->is_text && vc->num && i < vr->n; i++)
            if (!vc->text[i]) {
                char buf[40];
                formula_format_number(vc->num[i], buf, sizeof buf);
                if (!(vc->text[i] = strpool_intern(vc->pool, buf, strlen(buf))))
                    return pl_fail(err, PL_ENOMEM, "out of memory");
            }
    }
    return PL_OK;
}
