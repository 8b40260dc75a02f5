/* report.c - see report.h.  One pass over the compiled-in reports/NN_name.sql files: install
 * each file's views (TEMP, on this connection only), read a table's rows or a figure's
 * curves, and render them as Markdown, HTML and CSV; then the PDF from the HTML.  The figure
 * files after the last table are drawn meanwhile on a second connection (figure_job). */
#include "report.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <pthread.h>
#include <stdio.h>
#include <sys/stat.h>

#include "base/blob.h"
#include "base/db.h"
#include "base/embedded_sql.h"
#include "fit/fit_plan.h"
#include "pdf.h"
#include "plot.h"
#include "base/progress.h"
#include "base/sbuf.h"
#include "stats/lmmstat.h"

#define REPORT_MAX_COLS 64
#define REPORT_MAX_LEVELS 16
#define REPORT_MAX_NAMES 512
#define REPORT_MAX_ONCE 4       /* `-- once:` views of one file */
#define REPORT_MAX_ONCE_ALL 32  /* of the whole report (more are read as views) */

/* ---- the declarative header of a report file ------------------------------------------- */

typedef enum { FILE_HELPER, FILE_TABLE, FILE_FIGURE } file_kind;

typedef struct report_file {
    file_kind kind;
    char name[64];                   /* from reports/NN_name.sql */
    char view[80];                   /* report_<name> */
    char title[256];
    char unit[64];                   /* -- unit: the unit of every value of a compare table */
    char empty[256];                 /* -- empty: the command that fills the table */
    char marks[64];                  /* -- marks: the view of a figure's event marks */
    char once[REPORT_MAX_ONCE][64];  /* -- once: views evaluated once, when the file has run */
    size_t nonce;
    int compare;                     /* -- layout: compare */
    sbuf note, caption;
    size_t nsteps;
    fit_plan_step steps[64];
    const char *sql, *path;
} report_file;

static void trim(char *s)
{
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    size_t a = 0;
    while (s[a] == ' ' || s[a] == '\t')
        a++;
    memmove(s, s + a, n - a + 1);
}

static int header_value(const char *line, const char *key, char *out, size_t n)
{
    size_t k = strlen(key);
    if (strncmp(line, key, k) != 0)
        return 0;
    snprintf(out, n, "%s", line + k);
    trim(out);
    return 1;
}

static void file_free(report_file *t)
{
    sbuf_free(&t->note);
    sbuf_free(&t->caption);
}

static int parse_file(const struct embedded_sql *f, report_file *t, pl_err *err)
{
    memset(t, 0, sizeof *t);
    sbuf_init(&t->note);
    sbuf_init(&t->caption);
    const char *base = strrchr(f->name, '/') + 1;
    const char *us = strchr(base, '_');
    const char *dot = strrchr(base, '.');
    if (!us || !dot || dot <= us + 1 || (size_t)(dot - us - 1) >= sizeof t->name)
        return pl_fail(err, PL_EMALFORMED, "%s: report files are named reports/NN_name.sql", f->name);
    snprintf(t->name, sizeof t->name, "%.*s", (int)(dot - us - 1), us + 1);
    snprintf(t->view, sizeof t->view, "report_%s", t->name);
    t->sql = f->text;
    t->path = f->name;
    t->kind = FILE_HELPER;
    const char *line = f->text;
    while (*line) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        char buf[1024], v[1024];
        snprintf(buf, sizeof buf, "%.*s", (int)(len < sizeof buf ? len : sizeof buf - 1), line);
        if (header_value(buf, "-- title:", v, sizeof v)) {
            snprintf(t->title, sizeof t->title, "%.255s", v);
            t->kind = FILE_TABLE;
        } else if (header_value(buf, "-- figure:", v, sizeof v)) {
            snprintf(t->title, sizeof t->title, "%.255s", v);
            t->kind = FILE_FIGURE;
        } else if (header_value(buf, "-- note:", v, sizeof v)) {
            sbuf_addf(&t->note, "%s%s", t->note.len ? " " : "", v);
        } else if (header_value(buf, "-- caption:", v, sizeof v)) {
            sbuf_addf(&t->caption, "%s%s", t->caption.len ? " " : "", v);
        } else if (header_value(buf, "-- unit:", v, sizeof v)) {
            snprintf(t->unit, sizeof t->unit, "%.63s", v);
        } else if (header_value(buf, "-- empty:", v, sizeof v)) {
            snprintf(t->empty, sizeof t->empty, "%.255s", v);
        } else if (header_value(buf, "-- marks:", v, sizeof v)) {
            snprintf(t->marks, sizeof t->marks, "%.63s", v);
        } else if (header_value(buf, "-- once:", v, sizeof v)) {
            if (t->nonce == REPORT_MAX_ONCE)
                return pl_fail(err, PL_EMALFORMED, "%s: more than %d `-- once:` views", f->name, REPORT_MAX_ONCE);
            snprintf(t->once[t->nonce++], sizeof t->once[0], "%.63s", v);
        } else if (header_value(buf, "-- layout:", v, sizeof v)) {
            if (strcmp(v, "compare") != 0)
                return pl_fail(err, PL_EMALFORMED, "%s: unknown layout \"%s\" (compare or none)", f->name, v);
            t->compare = 1;
        }
        line = end ? end + 1 : line + len;
    }
    return fit_plan_parse(f->text, f->name, t->steps, sizeof t->steps / sizeof t->steps[0], &t->nsteps, err);
}

/* ---- names -------------------------------------------------------------------------------- */

typedef struct name_entry {
    char *name, *label, *unit;
} name_entry;

typedef struct names {
    size_t n;
    name_entry e[REPORT_MAX_NAMES];
} names;

static void names_free(names *nm)
{
    for (size_t i = 0; i < nm->n; i++) {
        free(nm->e[i].name);
        free(nm->e[i].label);
        free(nm->e[i].unit);
    }
    nm->n = 0;
}

static void names_load(sqlite3 *db, names *nm)
{
    sqlite3_stmt *st;
    nm->n = 0;
    if (sqlite3_prepare_v2(db, "SELECT name, label, unit FROM report_name", -1, &st, NULL) != SQLITE_OK)
        return;
    while (nm->n < REPORT_MAX_NAMES && sqlite3_step(st) == SQLITE_ROW) {
        const char *a = (const char *)sqlite3_column_text(st, 0), *b = (const char *)sqlite3_column_text(st, 1),
                   *c = (const char *)sqlite3_column_text(st, 2);
        if (!a || !b)
            continue;
        name_entry *e = &nm->e[nm->n++];
        e->name = strdup(a);
        e->label = strdup(b);
        e->unit = c ? strdup(c) : NULL;
    }
    sqlite3_finalize(st);
}

static const name_entry *name_find(const names *nm, const char *name)
{
    for (size_t i = 0; name && i < nm->n; i++)
        if (nm->e[i].name && !strcmp(nm->e[i].name, name))
            return &nm->e[i];
    return NULL;
}

/* The printed label of name ("Ball speed"), or the name itself. */
static const char *name_label(const names *nm, const char *name)
{
    const name_entry *e = name_find(nm, name);
    return e && e->label ? e->label : name;
}

static const char *name_unit(const names *nm, const char *name)
{
    const name_entry *e = name_find(nm, name);
    return e ? e->unit : NULL;
}

/* ---- escaping ------------------------------------------------------------------------------- */

void report_html_escape(sbuf *out, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': sbuf_adds(out, "&amp;"); break;
        case '<': sbuf_adds(out, "&lt;"); break;
        case '>': sbuf_adds(out, "&gt;"); break;
        case '"': sbuf_adds(out, "&quot;"); break;
        case '\'': sbuf_adds(out, "&#39;"); break;
        default: sbuf_add(out, s, 1);
        }
    }
}

void report_md_escape(sbuf *out, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': sbuf_adds(out, "&amp;"); break;
        case '<': sbuf_adds(out, "&lt;"); break;
        case '>': sbuf_adds(out, "&gt;"); break;
        case '\n': case '\r': sbuf_add(out, " ", 1); break;
        case '\\': case '`': case '*': case '_': case '[': case ']': case '|': case '#':
            sbuf_add(out, "\\", 1);
            sbuf_add(out, s, 1);
            break;
        default: sbuf_add(out, s, 1);
        }
    }
}

void report_csv_field(sbuf *b, const char *s)
{
    if (s)
        sbuf_add_quoted(b, s);
}

/* ---- the number formatter: one rule for every table ---------------------------------------- */

int report_decimals(double v)
{
    if (!isfinite(v) || v == 0)
        return 2;
    int e = (int)floor(log10(fabs(v)) + 1e-12);
    int d = 2 - e;
    return d < 0 ? 0 : d > 6 ? 6 : d;
}

static void fixed(char *buf, size_t n, double v, int dec)
{
    snprintf(buf, n, "%.*f", dec, v);
    /* no "-0.0" */
    int zero = 1;
    for (const char *p = buf; *p; p++)
        zero &= *p == '-' || *p == '0' || *p == '.';
    if (zero && buf[0] == '-')
        memmove(buf, buf + 1, strlen(buf));
}

void report_format_number(char *buf, size_t n, double v)
{
    if (!isfinite(v))
        snprintf(buf, n, "-");
    else
        fixed(buf, n, v, report_decimals(v));
}

void report_format_p(char *buf, size_t n, double p)
{
    if (!isfinite(p))
        snprintf(buf, n, "-");
    else if (p < 0.001)
        snprintf(buf, n, "< 0.001");
    else
        snprintf(buf, n, "%.3f", p);
}

void report_format_mean_sd(char *buf, size_t n, double mean, double sd)
{
    if (!isfinite(mean)) {
        snprintf(buf, n, "-");
        return;
    }
    int dec = report_decimals(isfinite(sd) && fabs(sd) > fabs(mean) ? sd : mean);
    char a[64], b[64];
    fixed(a, sizeof a, mean, dec);
    if (isfinite(sd)) {
        fixed(b, sizeof b, sd, dec);
        snprintf(buf, n, "%s ± %s", a, b);
    } else {
        snprintf(buf, n, "%s", a);
    }
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

static int is_p_column(const char *name) { return !strcmp(name, "p") || !strcmp(name, "p_adj") || ends_with(name, "_p"); }

/* ---- a grid of printed cells: Markdown, HTML, terminal and CSV come from it ----------------- */

typedef struct grid {
    size_t ncol, nrow, cap;
    char *head[REPORT_MAX_COLS];     /* printed header of each column */
    char *group[REPORT_MAX_COLS];    /* a header over several columns (HTML), or NULL */
    char **cell;                     /* nrow x ncol printed cells */
    int *span;                       /* nrow x ncol: rows the cell covers; 0 under a spanning cell */
    int text[REPORT_MAX_COLS];       /* 1: a column of words (left-aligned, may wrap) */
    int own_head[REPORT_MAX_COLS];   /* 1: in one-row headers (Markdown, terminal) the head alone */
} grid;

static void grid_free(grid *g)
{
    for (size_t i = 0; i < g->nrow * g->ncol; i++)
        free(g->cell[i]);
    free(g->cell);
    free(g->span);
    for (size_t c = 0; c < g->ncol; c++) {
        free(g->head[c]);
        free(g->group[c]);
    }
    memset(g, 0, sizeof *g);
}

static int grid_add_col(grid *g, const char *group, const char *head)
{
    if (g->ncol == REPORT_MAX_COLS || g->nrow)
        return -1;
    g->group[g->ncol] = group ? strdup(group) : NULL;
    g->head[g->ncol++] = strdup(head);
    return 0;
}

/* A new row of empty cells; returns its index or -1. */
static long grid_add_row(grid *g)
{
    if (g->nrow == g->cap) {
        size_t cap = g->cap ? 2 * g->cap : 16;
        char **c = realloc(g->cell, cap * g->ncol * sizeof *c);
        if (!c)
            return -1;
        g->cell = c;
        int *s = realloc(g->span, cap * g->ncol * sizeof *s);
        if (!s)
            return -1;
        g->span = s;
        g->cap = cap;
    }
    for (size_t c = 0; c < g->ncol; c++) {
        g->cell[g->nrow * g->ncol + c] = NULL;
        g->span[g->nrow * g->ncol + c] = 1;
    }
    return (long)g->nrow++;
}

static void grid_set(grid *g, size_t r, size_t c, const char *text)
{
    free(g->cell[r * g->ncol + c]);
    g->cell[r * g->ncol + c] = strdup(text ? text : "");
}

static const char *grid_get(const grid *g, size_t r, size_t c)
{
    const char *s = g->cell[r * g->ncol + c];
    return s ? s : "";
}

static void render_md(const grid *g, sbuf *md)
{
    sbuf_adds(md, "\n|");
    for (size_t c = 0; c < g->ncol; c++) {
        sbuf_add(md, " ", 1);
        if (g->group[c] && !g->own_head[c]) {
            report_md_escape(md, g->group[c]);
            sbuf_add(md, " ", 1);
        }
        report_md_escape(md, g->head[c]);
        sbuf_adds(md, " |");
    }
    sbuf_adds(md, "\n|");
    for (size_t c = 0; c < g->ncol; c++)
        sbuf_adds(md, c ? " ---: |" : " :--- |");
    sbuf_adds(md, "\n");
    for (size_t r = 0; r < g->nrow; r++) {
        sbuf_add(md, "|", 1);
        for (size_t c = 0; c < g->ncol; c++) {
            sbuf_add(md, " ", 1);
            if (g->span[r * g->ncol + c])
                report_md_escape(md, grid_get(g, r, c));
            sbuf_adds(md, " |");
        }
        sbuf_adds(md, "\n");
    }
}

static void render_html(const grid *g, sbuf *html)
{
    int groups = 0;
    for (size_t c = 0; c < g->ncol; c++)
        groups |= g->group[c] != NULL;
    sbuf_adds(html, "<table>\n<thead>\n<tr>");
    for (size_t c = 0; c < g->ncol; c++) {
        if (!groups) {
            sbuf_adds(html, "<th>");
            report_html_escape(html, g->head[c]);
            sbuf_adds(html, "</th>");
        } else if (!g->group[c]) {
            sbuf_adds(html, "<th rowspan=\"2\">");
            report_html_escape(html, g->head[c]);
            sbuf_adds(html, "</th>");
        } else if (c == 0 || !g->group[c - 1] || strcmp(g->group[c - 1], g->group[c]) != 0) {
            size_t k = c;
            while (k < g->ncol && g->group[k] && !strcmp(g->group[k], g->group[c]))
                k++;
            sbuf_addf(html, "<th colspan=\"%zu\">", k - c);
            report_html_escape(html, g->group[c]);
            sbuf_adds(html, "</th>");
        }
    }
    sbuf_adds(html, "</tr>\n");
    if (groups) {
        sbuf_adds(html, "<tr>");
        for (size_t c = 0; c < g->ncol; c++)
            if (g->group[c]) {
                sbuf_adds(html, "<th>");
                report_html_escape(html, g->head[c]);
                sbuf_adds(html, "</th>");
            }
        sbuf_adds(html, "</tr>\n");
    }
    sbuf_adds(html, "</thead>\n<tbody>\n");
    for (size_t r = 0; r < g->nrow; r++) {
        /* One tbody per row group (a quantity and its pairs), so that a page break falls
         * between groups; a long table repeats its head on every printed page. */
        if (r > 0 && g->span[r * g->ncol] > 1)
            sbuf_adds(html, "</tbody>\n<tbody>\n");
        else if (r > 0 && g->span[r * g->ncol] == 1 && g->span[(r - 1) * g->ncol] == 0)
            sbuf_adds(html, "</tbody>\n<tbody>\n");
        sbuf_adds(html, "<tr>");
        for (size_t c = 0; c < g->ncol; c++) {
            int span = g->span[r * g->ncol + c];
            if (!span)
                continue;
            const char *cls = c == 0 || g->text[c] ? " class=\"row\"" : "";
            if (span > 1)
                sbuf_addf(html, "<td rowspan=\"%d\"%s>", span, cls);
            else
                sbuf_addf(html, "<td%s>", cls);
            report_html_escape(html, grid_get(g, r, c));
            sbuf_adds(html, "</td>");
        }
        sbuf_adds(html, "</tr>\n");
    }
    sbuf_adds(html, "</tbody>\n</table>\n");
}

static size_t utf8_width(const char *s)
{
    size_t n = 0;
    for (; *s; s++)
        n += ((unsigned char)*s & 0xC0) != 0x80;
    return n;
}

static void render_echo(const report_file *t, const grid *g, FILE *echo)
{
    size_t width[REPORT_MAX_COLS];
    char head[REPORT_MAX_COLS][192];
    for (size_t c = 0; c < g->ncol; c++) {
        int pre = g->group[c] && !g->own_head[c];
        snprintf(head[c], sizeof head[c], "%s%s%s", pre ? g->group[c] : "", pre ? " " : "", g->head[c]);
        width[c] = utf8_width(head[c]);
        for (size_t r = 0; r < g->nrow; r++) {
            size_t w = g->span[r * g->ncol + c] ? utf8_width(grid_get(g, r, c)) : 0;
            width[c] = w > width[c] ? w : width[c];
        }
    }
    fprintf(echo, "\n%s\n", t->title);
    for (size_t c = 0; c < g->ncol; c++)
        fprintf(echo, "%s%*s  ", head[c], (int)(width[c] - utf8_width(head[c])), "");
    fputc('\n', echo);
    for (size_t r = 0; r < g->nrow; r++) {
        for (size_t c = 0; c < g->ncol; c++) {
            const char *v = g->span[r * g->ncol + c] ? grid_get(g, r, c) : "";
            fprintf(echo, "%s%*s  ", v, (int)(width[c] - utf8_width(v)), "");
        }
        fputc('\n', echo);
    }
}

/* ---- plain tables: one printed row per view row --------------------------------------------- */

static char *column_head(const names *nm, const char *col, int merged)
{
    char base[128], buf[320];
    snprintf(base, sizeof base, "%.*s", merged ? (int)(strlen(col) - 5) : (int)strlen(col), col);
    const char *label = name_label(nm, base), *unit = name_unit(nm, base);
    snprintf(buf, sizeof buf, "%s%s%s%s%s", label, unit ? " (" : "", unit ? unit : "", unit ? ")" : "",
             merged ? ", mean ± SD" : "");
    return strdup(buf);
}

/* Reads the view into a grid (printed) and csv (raw, every column).  Returns the row count
 * or -1 with err filled. */
static long plain_table(sqlite3 *db, const report_file *t, const names *nm, grid *g, sbuf *csv, pl_err *err)
{
    char sql[160];
    snprintf(sql, sizeof sql, "SELECT * FROM \"%s\"", t->view);
    sqlite3_stmt *st;
    if (db_prepare(db, sql, &st, err))
        return -1;
    size_t ncol = (size_t)sqlite3_column_count(st);
    if (ncol > REPORT_MAX_COLS) {
        sqlite3_finalize(st);
        pl_fail(err, PL_EUNSUPPORTED, "view %s has more than %d columns", t->view, REPORT_MAX_COLS);
        return -1;
    }
    int merged[REPORT_MAX_COLS] = {0};
    const char *cname[REPORT_MAX_COLS];
    for (size_t c = 0; c < ncol; c++)
        cname[c] = sqlite3_column_name(st, (int)c);
    for (size_t c = 0; c + 1 < ncol; c++) {
        size_t a = strlen(cname[c]);
        if (ends_with(cname[c], "_mean") && ends_with(cname[c + 1], "_sd") &&
            strncmp(cname[c], cname[c + 1], a - 5) == 0 && strlen(cname[c + 1]) == a - 2) {
            merged[c] = 1;
            merged[c + 1] = 2;
        }
    }
    size_t gcol[REPORT_MAX_COLS];
    for (size_t c = 0; c < ncol; c++) {
        if (c)
            sbuf_add(csv, ",", 1);
        report_csv_field(csv, cname[c]);
        if (merged[c] == 2)
            continue;
        char *h = column_head(nm, cname[c], merged[c] == 1);
        gcol[c] = g->ncol;
        grid_add_col(g, NULL, h ? h : cname[c]);
        free(h);
    }
    sbuf_add(csv, "\n", 1);
    int s;
    long rows = 0;
    while ((s = sqlite3_step(st)) == SQLITE_ROW) {
        long r = grid_add_row(g);
        if (r < 0) {
            sqlite3_finalize(st);
            pl_fail(err, PL_ENOMEM, "out of memory reading %s", t->view);
            return -1;
        }
        rows++;
        for (size_t c = 0; c < ncol; c++) {
            int type = sqlite3_column_type(st, (int)c);
            char buf[256];
            if (c)
                sbuf_add(csv, ",", 1);
            if (type == SQLITE_INTEGER)
                sbuf_addf(csv, "%lld", sqlite3_column_int64(st, (int)c));
            else if (type == SQLITE_FLOAT)
                sbuf_addf(csv, "%.17g", sqlite3_column_double(st, (int)c));
            else if (type != SQLITE_NULL)
                report_csv_field(csv, (const char *)sqlite3_column_text(st, (int)c));
            if (merged[c] == 2)
                continue;
            if (merged[c] == 1) {
                double m = type == SQLITE_NULL ? NAN : sqlite3_column_double(st, (int)c);
                double sd = sqlite3_column_type(st, (int)c + 1) == SQLITE_NULL ? NAN : sqlite3_column_double(st, (int)c + 1);
                report_format_mean_sd(buf, sizeof buf, m, sd);
            } else if (type == SQLITE_NULL) {
                snprintf(buf, sizeof buf, "-");
            } else if (type == SQLITE_INTEGER) {
                snprintf(buf, sizeof buf, "%lld", sqlite3_column_int64(st, (int)c));
            } else if (type == SQLITE_FLOAT) {
                if (is_p_column(cname[c]))
                    report_format_p(buf, sizeof buf, sqlite3_column_double(st, (int)c));
                else
                    report_format_number(buf, sizeof buf, sqlite3_column_double(st, (int)c));
            } else {
                g->text[gcol[c]] = 1;
                const char *v = (const char *)sqlite3_column_text(st, (int)c);
                /* A column named per carries the scale of the predictor before it: its unit follows. */
                const char *unit = !strcmp(cname[c], "per") && c > 0 && sqlite3_column_type(st, (int)c - 1) == SQLITE_TEXT
                                       ? name_unit(nm, (const char *)sqlite3_column_text(st, (int)c - 1))
                                       : NULL;
                snprintf(buf, sizeof buf, "%s%s%s", name_label(nm, v ? v : ""), unit ? " " : "", unit ? unit : "");
            }
            grid_set(g, (size_t)r, gcol[c], buf);
        }
        sbuf_add(csv, "\n", 1);
    }
    sqlite3_finalize(st);
    if (s != SQLITE_DONE) {
        db_fail(db, t->view, err);
        return -1;
    }
    return rows;
}

/* ---- comparison tables: one row per quantity, a column block per level, every pair -------- */

typedef struct cmp_level {
    char code[32];
    double ord;
} cmp_level;

typedef struct cmp_cell {
    int has;
    double n, n_groups, mean, sd;
} cmp_cell;

typedef struct cmp_pair {
    int has;
    double estimate, lower, upper, p, p_adj;
} cmp_pair;

typedef struct cmp_row {
    char quantity[256];
    cmp_cell cell[REPORT_MAX_LEVELS];
    cmp_pair pair[REPORT_MAX_LEVELS][REPORT_MAX_LEVELS]; /* [a][b]: a left of b */
    int any_pair;
} cmp_row;

static int level_index(cmp_level *lv, size_t *nlv, const char *code, double ord, int add)
{
    for (size_t i = 0; i < *nlv; i++)
        if (!strcmp(lv[i].code, code))
            return (int)i;
    if (!add || *nlv == REPORT_MAX_LEVELS)
        return -1;
    snprintf(lv[*nlv].code, sizeof lv[*nlv].code, "%s", code);
    lv[*nlv].ord = ord;
    return (int)(*nlv)++;
}

static double col_real(sqlite3_stmt *st, int c)
{
    return sqlite3_column_type(st, c) == SQLITE_NULL ? NAN : sqlite3_column_double(st, c);
}

static long compare_table(sqlite3 *db, const report_file *t, const names *nm, grid *g, sbuf *csv, int *capped,
                          pl_err *err)
{
    char sql[1024];
    snprintf(sql, sizeof sql,
             "SELECT quantity, level, level_ord, n, n_groups, mean, sd, contrast, estimate, lower, upper, p, p_adj "
             "FROM \"%s\"",
             t->view);
    sqlite3_stmt *st;
    if (db_prepare(db, sql, &st, err))
        return -1;
    cmp_row *rows = NULL;
    size_t nrow = 0, cap = 0;
    cmp_level lv[REPORT_MAX_LEVELS];
    size_t nlv = 0;
    int s, levels_dropped = 0;
    /* Pass 1: the levels (the column order) and the rows' level cells. */
    while ((s = sqlite3_step(st)) == SQLITE_ROW) {
        const char *q = (const char *)sqlite3_column_text(st, 0);
        if (!q)
            continue;
        size_t r = 0;
        while (r < nrow && strcmp(rows[r].quantity, q) != 0)
            r++;
        if (r == nrow) {
            if (nrow == cap) {
                cap = cap ? 2 * cap : 8;
                cmp_row *nr = realloc(rows, cap * sizeof *nr);
                if (!nr) {
                    free(rows);
                    sqlite3_finalize(st);
                    pl_fail(err, PL_ENOMEM, "out of memory reading %s", t->view);
                    return -1;
                }
                rows = nr;
            }
            memset(&rows[nrow], 0, sizeof rows[nrow]);
            snprintf(rows[nrow].quantity, sizeof rows[nrow].quantity, "%s", q);
            nrow++;
        }
        const char *level = (const char *)sqlite3_column_text(st, 1);
        if (level) {
            double ord = col_real(st, 2);
            int li = level_index(lv, &nlv, level, isfinite(ord) ? ord : 1e9, 1);
            levels_dropped |= li < 0;
            if (li >= 0)
                rows[r].cell[li] = (cmp_cell){1, col_real(st, 3), col_real(st, 4), col_real(st, 5), col_real(st, 6)};
        }
    }
    if (s != SQLITE_DONE) {
        free(rows);
        sqlite3_finalize(st);
        db_fail(db, t->view, err);
        return -1;
    }
    /* The column order: by level_ord, then code.  Cells move with their level. */
    size_t perm[REPORT_MAX_LEVELS];
    for (size_t i = 0; i < nlv; i++)
        perm[i] = i;
    for (size_t i = 1; i < nlv; i++)
        for (size_t j = i; j > 0; j--) {
            cmp_level *a = &lv[perm[j - 1]], *b = &lv[perm[j]];
            if (a->ord > b->ord || (a->ord == b->ord && strcmp(a->code, b->code) > 0)) {
                size_t x = perm[j];
                perm[j] = perm[j - 1];
                perm[j - 1] = x;
            } else {
                break;
            }
        }
    /* Pass 2: the contrasts, each turned to the column order (left minus right). */
    sqlite3_reset(st);
    while ((s = sqlite3_step(st)) == SQLITE_ROW) {
        const char *q = (const char *)sqlite3_column_text(st, 0), *con = (const char *)sqlite3_column_text(st, 7);
        if (!q || !con)
            continue;
        const char *dash = strstr(con, " - ");
        if (!dash)
            continue;
        char a[32], b[32];
        snprintf(a, sizeof a, "%.*s", (int)(dash - con), con);
        snprintf(b, sizeof b, "%s", dash + 3);
        int ia = level_index(lv, &nlv, a, 0, 0), ib = level_index(lv, &nlv, b, 0, 0);
        if (ia < 0 || ib < 0 || ia == ib)
            continue;
        size_t pa = 0, pb = 0;
        for (size_t i = 0; i < nlv; i++) {
            if (perm[i] == (size_t)ia)
                pa = i;
            if (perm[i] == (size_t)ib)
                pb = i;
        }
        size_t r = 0;
        while (r < nrow && strcmp(rows[r].quantity, q) != 0)
            r++;
        if (r == nrow)
            continue;
        double est = col_real(st, 8), lo = col_real(st, 9), hi = col_real(st, 10);
        cmp_pair pr = {1, est, lo, hi, col_real(st, 11), col_real(st, 12)};
        if (pa > pb) {
            size_t x = pa;
            pa = pb;
            pb = x;
            pr.estimate = -est;
            pr.lower = -hi;
            pr.upper = -lo;
        }
        rows[r].pair[pa][pb] = pr;
        rows[r].any_pair = 1;
    }
    sqlite3_finalize(st);
    if (s != SQLITE_DONE) {
        free(rows);
        db_fail(db, t->view, err);
        return -1;
    }

    /* Columns. */
    const char *unit = t->unit[0] ? t->unit : NULL;
    char head[256], grp[128];
    grid_add_col(g, NULL, unit ? "Quantity" : "Quantity (unit)");
    for (size_t i = 0; i < nlv; i++) {
        snprintf(grp, sizeof grp, "%s", lv[perm[i]].code);
        snprintf(head, sizeof head, "mean ± SD%s%s%s", unit ? " (" : "", unit ? unit : "", unit ? ")" : "");
        grid_add_col(g, grp, head);
        grid_add_col(g, grp, "n (pitchers)");
    }
    snprintf(grp, sizeof grp, "Mixed-model contrast (left minus right)");
    size_t first_contrast = g->ncol;
    grid_add_col(g, grp, "Contrast");
    g->text[g->ncol - 1] = 1;
    snprintf(head, sizeof head, "Estimate%s%s%s", unit ? " (" : "", unit ? unit : "", unit ? ")" : "");
    grid_add_col(g, grp, head);
    snprintf(head, sizeof head, "95 %% CI%s%s%s", unit ? " (" : "", unit ? unit : "", unit ? ")" : "");
    grid_add_col(g, grp, head);
    grid_add_col(g, grp, "p");
    grid_add_col(g, grp, "p adj. (Tukey)");
    for (size_t c = first_contrast; c < g->ncol; c++)
        g->own_head[c] = 1;

    /* CSV: one line per quantity and pair, raw values. */
    report_csv_field(csv, "quantity");
    sbuf_add(csv, ",", 1);
    report_csv_field(csv, "label");
    for (size_t i = 0; i < nlv; i++) {
        const char *code = lv[perm[i]].code;
        static const char *const suffix[4] = {"mean", "sd", "n", "pitchers"};
        for (int k = 0; k < 4; k++) {
            char h[64];
            snprintf(h, sizeof h, "%s_%s", code, suffix[k]);
            sbuf_add(csv, ",", 1);
            report_csv_field(csv, h);
        }
    }
    sbuf_adds(csv, ",\"contrast\",\"estimate\",\"lower\",\"upper\",\"p\",\"p_adj\"\n");

    long printed = 0;
    for (size_t r = 0; r < nrow; r++) {
        cmp_row *row = &rows[r];
        /* The pairs shown: every pair of this row's levels when the row has contrasts. */
        size_t pa[REPORT_MAX_LEVELS * REPORT_MAX_LEVELS], pb[REPORT_MAX_LEVELS * REPORT_MAX_LEVELS], np = 0;
        if (row->any_pair)
            for (size_t i = 0; i < nlv; i++)
                for (size_t j = i + 1; j < nlv; j++)
                    if ((row->cell[perm[i]].has && row->cell[perm[j]].has) || row->pair[i][j].has) {
                        pa[np] = i;
                        pb[np++] = j;
                    }
        size_t sub = np ? np : 1;
        char label[320];
        const char *qunit = name_unit(nm, row->quantity);
        snprintf(label, sizeof label, "%s%s%s%s", name_label(nm, row->quantity), !unit && qunit ? " (" : "",
                 !unit && qunit ? qunit : "", !unit && qunit ? ")" : "");
        for (size_t k = 0; k < sub; k++) {
            long gr = grid_add_row(g);
            if (gr < 0) {
                free(rows);
                pl_fail(err, PL_ENOMEM, "out of memory reading %s", t->view);
                return -1;
            }
            printed++;
            size_t c = 0;
            char buf[256];
            if (k == 0) {
                grid_set(g, (size_t)gr, c, label);
                g->span[(size_t)gr * g->ncol + c] = (int)sub;
            } else {
                g->span[(size_t)gr * g->ncol + c] = 0;
            }
            c++;
            for (size_t i = 0; i < nlv; i++, c += 2) {
                const cmp_cell *cl = &row->cell[perm[i]];
                if (k == 0) {
                    if (cl->has)
                        report_format_mean_sd(buf, sizeof buf, cl->mean, cl->sd);
                    grid_set(g, (size_t)gr, c, cl->has ? buf : "-");
                    if (cl->has && isfinite(cl->n) && isfinite(cl->n_groups))
                        snprintf(buf, sizeof buf, "%.0f (%.0f)", cl->n, cl->n_groups);
                    else if (cl->has && isfinite(cl->n))
                        snprintf(buf, sizeof buf, "%.0f", cl->n);
                    else
                        snprintf(buf, sizeof buf, "-");
                    grid_set(g, (size_t)gr, c + 1, buf);
                    g->span[(size_t)gr * g->ncol + c] = g->span[(size_t)gr * g->ncol + c + 1] = (int)sub;
                } else {
                    g->span[(size_t)gr * g->ncol + c] = g->span[(size_t)gr * g->ncol + c + 1] = 0;
                }
            }
            const cmp_pair *pr = np ? &row->pair[pa[k]][pb[k]] : NULL;
            if (np) {
                snprintf(buf, sizeof buf, "%s - %s", lv[perm[pa[k]]].code, lv[perm[pb[k]]].code);
                grid_set(g, (size_t)gr, c, buf);
            }
            c++;
            if (pr && pr->has) {
                int dec = report_decimals(fmax(fabs(pr->estimate), fmax(fabs(pr->lower), fabs(pr->upper))));
                if (isfinite(pr->estimate))
                    fixed(buf, sizeof buf, pr->estimate, dec);
                else
                    snprintf(buf, sizeof buf, "-");
                grid_set(g, (size_t)gr, c, buf);
                if (isfinite(pr->lower) && isfinite(pr->upper)) {
                    char lo[64], hi[64];
                    fixed(lo, sizeof lo, pr->lower, dec);
                    fixed(hi, sizeof hi, pr->upper, dec);
                    snprintf(buf, sizeof buf, "%s to %s", lo, hi);
                } else {
                    snprintf(buf, sizeof buf, "-");
                }
                grid_set(g, (size_t)gr, c + 1, buf);
                report_format_p(buf, sizeof buf, pr->p);
                grid_set(g, (size_t)gr, c + 2, buf);
                report_format_p(buf, sizeof buf, pr->p_adj);
                grid_set(g, (size_t)gr, c + 3, buf);
            } else {
                for (int x = 0; x < 4; x++)
                    grid_set(g, (size_t)gr, c + (size_t)x, np ? "-" : "");
            }
            /* CSV line */
            report_csv_field(csv, row->quantity);
            sbuf_add(csv, ",", 1);
            report_csv_field(csv, name_label(nm, row->quantity));
            for (size_t i = 0; i < nlv; i++) {
                const cmp_cell *cl = &row->cell[perm[i]];
                double v[4] = {cl->mean, cl->sd, cl->n, cl->n_groups};
                for (int x = 0; x < 4; x++) {
                    sbuf_add(csv, ",", 1);
                    if (cl->has && isfinite(v[x]))
                        sbuf_addf(csv, "%.17g", v[x]);
                }
            }
            sbuf_add(csv, ",", 1);
            if (np) {
                snprintf(buf, sizeof buf, "%s - %s", lv[perm[pa[k]]].code, lv[perm[pb[k]]].code);
                report_csv_field(csv, buf);
            }
            double pv[5] = {pr ? pr->estimate : NAN, pr ? pr->lower : NAN, pr ? pr->upper : NAN, pr ? pr->p : NAN,
                            pr ? pr->p_adj : NAN};
            for (int x = 0; x < 5; x++) {
                sbuf_add(csv, ",", 1);
                if (pr && pr->has && isfinite(pv[x]))
                    sbuf_addf(csv, "%.17g", pv[x]);
            }
            sbuf_add(csv, "\n", 1);
        }
    }
    free(rows);
    *capped = levels_dropped;
    return printed;
}

/* ---- files ---------------------------------------------------------------------------------- */

static int write_text(const char *dir, const char *name, const sbuf *b, pl_err *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f)
        return pl_fail(err, PL_EIO, "%s: %s", path, strerror(errno));
    size_t n = fwrite(sbuf_str(b), 1, b->len, f);
    int bad = fclose(f) != 0 || n != b->len;
    return bad ? pl_fail(err, PL_EIO, "%s: write error", path) : PL_OK;
}

/* A figure whose PNG and PDF files are drawn after report.html is written, while Chromium
 * prints it (report_write): a copy of its data, its file name and title, and where its
 * Markdown ends (for the note when a file cannot be written then). */
typedef struct later_figure {
    plot_figure *fig;
    char *name, *title;
    size_t md_end;
} later_figure;

typedef struct doc {
    const report_options *o;
    sbuf md, html, toc_md, toc_html;
    int nfig;
    int later_on;            /* 1: PNG and PDF files drawn later (later_figure) */
    later_figure *later;
    size_t nlater, later_cap;
} doc;

static void later_free(doc *d)
{
    for (size_t i = 0; i < d->nlater; i++) {
        free(d->later[i].fig);
        free(d->later[i].name);
        free(d->later[i].title);
    }
    free(d->later);
    d->later = NULL;
    d->nlater = d->later_cap = 0;
}

/* Queues fig's PNG and PDF; 0 when out of memory (they are drawn now instead). */
static int later_add(doc *d, const plot_figure *fig, const char *name, const char *title)
{
    if (d->nlater == d->later_cap) {
        size_t cap = d->later_cap ? 2 * d->later_cap : 16;
        later_figure *l = realloc(d->later, cap * sizeof *l);
        if (!l)
            return 0;
        d->later = l;
        d->later_cap = cap;
    }
    later_figure *l = &d->later[d->nlater];
    l->fig = plot_figure_copy(fig);
    l->name = strdup(name);
    l->title = strdup(title);
    if (!l->fig || !l->name || !l->title) {
        free(l->fig);
        free(l->name);
        free(l->title);
        return 0;
    }
    d->nlater++;
    return 1;
}

/* The report's own words in Markdown: inline HTML made text, code spans kept as they are. */
static void md_own_text(sbuf *out, const char *s)
{
    int code = 0;
    for (; s && *s; s++) {
        if (*s == '`')
            code = !code;
        if (code || *s == '`')
            sbuf_add(out, s, 1);
        else if (*s == '<')
            sbuf_adds(out, "&lt;");
        else if (*s == '>')
            sbuf_adds(out, "&gt;");
        else if (*s == '&')
            sbuf_adds(out, "&amp;");
        else if (*s == '*' || *s == '_' || *s == '|' || *s == '\\')
            sbuf_addf(out, "\\%c", *s);
        else
            sbuf_add(out, s, 1);
    }
}

static void note(doc *d, const char *cls, const char *text, int md_quote)
{
    sbuf_addf(&d->md, "\n%s", md_quote ? "> " : "");
    if (!strcmp(cls, "problem"))
        report_md_escape(&d->md, text);
    else
        md_own_text(&d->md, text);
    sbuf_adds(&d->md, "\n");
    sbuf_addf(&d->html, "<p class=\"%s\">", cls);
    report_html_escape(&d->html, text);
    sbuf_adds(&d->html, "</p>\n");
}

static void problem(doc *d, const char *title, const char *msg)
{
    if (d->o->msg)
        fprintf(d->o->msg, "report: %s: %s\n", title, msg);
    note(d, "problem", msg, 1);
}

/* The anchor of a table: "table-4" for "Table 4. ...", "table-4b" for "Table 4b. ...", else
 * (no number, or a numbered table's variant such as "Table 4b (lower body)") "table-<name>",
 * so that no two tables share an anchor. */
static void table_anchor(const report_file *t, char *buf, size_t n)
{
    const char *p = t->title;
    size_t k = 0;
    char num[16];
    if (strncmp(p, "Table ", 6) == 0)
        for (p += 6; k + 1 < sizeof num && (isdigit((unsigned char)*p) || islower((unsigned char)*p)); p++)
            num[k++] = *p;
    num[k] = '\0';
    if (k > 0 && isdigit((unsigned char)num[0]) && *p != ' ')
        snprintf(buf, n, "table-%s", num);
    else
        snprintf(buf, n, "table-%s", t->name);
}

static void toc_entry(doc *d, const char *anchor, const char *title)
{
    sbuf_adds(&d->toc_md, "- ");
    report_md_escape(&d->toc_md, title);
    sbuf_adds(&d->toc_md, "\n");
    sbuf_addf(&d->toc_html, "<li><a href=\"#%s\">", anchor);
    report_html_escape(&d->toc_html, title);
    sbuf_adds(&d->toc_html, "</a></li>\n");
}

static int plain_identifier(const char *x)
{
    if (!x || !*x)
        return 0;
    for (; *x; x++)
        if (!isalnum((unsigned char)*x) && *x != '_')
            return 0;
    return 1;
}

/* Whether plan step s cannot be fitted on the data in the database: its view has no row with
 * the columns the fit needs (the outcome, the formula's response for a fit step; and of a
 * comparison its factor and group), as when a cohort has no rear force plate or no
 * Newton-Euler model.  Then why gets "no row of VIEW has COLUMNS" and 1 is returned; 0 when
 * such rows are there, or when the columns cannot be told from the step (a response that is
 * an expression: fit --plan then says itself why it cannot fit). */
static int step_unfittable(sqlite3 *db, const fit_plan_step *s, char *why, size_t n)
{
    char resp[64] = "";
    if (s->compare) {
        snprintf(resp, sizeof resp, "%s", s->outcome);
    } else {
        const char *tilde = strchr(s->formula, '~');
        const char *a = s->formula;
        while (tilde && a < tilde && isspace((unsigned char)*a))
            a++;
        size_t len = tilde ? (size_t)(tilde - a) : 0;
        while (len && isspace((unsigned char)a[len - 1]))
            len--;
        if (len < sizeof resp)
            snprintf(resp, sizeof resp, "%.*s", (int)len, a);
    }
    if (!plain_identifier(s->view) || !plain_identifier(resp) ||
        (s->compare && (!plain_identifier(s->by) || !plain_identifier(s->group))))
        return 0;
    char sql[512];
    if (s->compare)
        snprintf(sql, sizeof sql, "SELECT EXISTS (SELECT 1 FROM \"%s\" WHERE \"%s\" IS NOT NULL AND \"%s\" IS NOT NULL "
                 "AND \"%s\" IS NOT NULL)", s->view, resp, s->by, s->group);
    else
        snprintf(sql, sizeof sql, "SELECT EXISTS (SELECT 1 FROM \"%s\" WHERE \"%s\" IS NOT NULL)", s->view, resp);
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        return 0;
    int none = sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 0) == 0;
    sqlite3_finalize(st);
    if (none && s->compare)
        snprintf(why, n, "no row of %s has %s, %s and %s", s->view, resp, s->by, s->group);
    else if (none)
        snprintf(why, n, "no row of %s has %s", s->view, resp);
    return none;
}

/* Plan steps of t whose results are not in the database: those fit --plan can fit as "a, b"
 * in run (how many: the return value), those it cannot as "a (why), b (why)" in cannot
 * (*ncannot of them). */
static size_t missing_steps(sqlite3 *db, const report_file *t, char *run, size_t n, char *cannot, size_t ncan,
                            size_t *ncannot)
{
    size_t k = 0;
    run[0] = cannot[0] = '\0';
    *ncannot = 0;
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "SELECT 1 FROM fit WHERE label = ?1", -1, &st, NULL) != SQLITE_OK)
        return 0;
    for (size_t i = 0; i < t->nsteps; i++) {
        sqlite3_bind_text(st, 1, t->steps[i].label, -1, SQLITE_STATIC);
        int found = sqlite3_step(st) == SQLITE_ROW;
        sqlite3_reset(st);
        if (found)
            continue;
        char why[256];
        if (step_unfittable(db, &t->steps[i], why, sizeof why)) {
            size_t len = strlen(cannot);
            snprintf(cannot + len, ncan - len, "%s%s (%s)", *ncannot ? ", " : "", t->steps[i].label, why);
            ++*ncannot;
        } else {
            size_t len = strlen(run);
            snprintf(run + len, n - len, "%s%s", k ? ", " : "", t->steps[i].label);
            k++;
        }
    }
    sqlite3_finalize(st);
    return k;
}

static int emit_table(sqlite3 *db, doc *d, const report_file *t, const names *nm, report_stats *stats, pl_err *err)
{
    char anchor[96];
    table_anchor(t, anchor, sizeof anchor);
    toc_entry(d, anchor, t->title);
    sbuf_addf(&d->md, "\n## ");
    report_md_escape(&d->md, t->title);
    sbuf_adds(&d->md, "\n");
    sbuf_addf(&d->html, "<section class=\"table\" id=\"%s\">\n<h2>", anchor);
    report_html_escape(&d->html, t->title);
    sbuf_adds(&d->html, "</h2>\n");

    grid g;
    memset(&g, 0, sizeof g);
    sbuf csv;
    sbuf_init(&csv);
    pl_err e;
    pl_clear(&e);
    int capped = 0;
    long rows = t->compare ? compare_table(db, t, nm, &g, &csv, &capped, &e) : plain_table(db, t, nm, &g, &csv, &e);
    if (capped) {
        char msg[128];
        snprintf(msg, sizeof msg, "only the first %d levels are shown", REPORT_MAX_LEVELS);
        problem(d, t->title, msg);
    }
    int rc = PL_OK;
    if (rows < 0) {
        problem(d, t->title, e.msg);
    } else {
        if (rows > 0) {
            render_md(&g, &d->md);
            render_html(&g, &d->html);
            if (d->o->echo)
                render_echo(t, &g, d->o->echo);
        }
        char miss[2048], cannot[8192];
        size_t ncannot = 0, nmiss = missing_steps(db, t, miss, sizeof miss, cannot, sizeof cannot, &ncannot);
        sbuf msg;
        sbuf_init(&msg);
        if (nmiss || ncannot)
            sbuf_addf(&msg, "%s: ", rows ? "Rows missing" : "No rows");
        if (nmiss) {
            sbuf_addf(&msg, "the plan step%s %s %s not in the database: run `pitchlab fit --plan`",
                      nmiss > 1 ? "s" : "", miss, nmiss > 1 ? "are" : "is");
            if (nmiss == 1)
                sbuf_addf(&msg, " (or `pitchlab fit --plan --step %s`)", miss);
            sbuf_adds(&msg, ".");
        }
        if (ncannot)
            sbuf_addf(&msg, "%s plan step%s cannot be fitted, %s no usable rows: %s.",
                      nmiss ? (ncannot > 1 ? " These" : " This") : (ncannot > 1 ? "these" : "this"),
                      ncannot > 1 ? "s" : "", ncannot > 1 ? "their view has" : "its view has", cannot);
        if (nmiss || ncannot) {
            problem(d, t->title, sbuf_str(&msg));
        } else if (rows == 0) {
            if (t->empty[0])
                sbuf_addf(&msg, "No rows yet: `%s` fills this table.", t->empty);
            else
                sbuf_adds(&msg, "No rows: the data this table needs are not in the database.");
            note(d, "empty", sbuf_str(&msg), 1);
        }
        sbuf_free(&msg);
        char name[96];
        snprintf(name, sizeof name, "%s.csv", t->name);
        rc = write_text(d->o->out_dir, name, &csv, err);
        stats->tables++;
        stats->tables_empty += rows == 0;
    }
    if (t->note.len)
        note(d, "note", sbuf_str(&t->note), 0);
    sbuf_adds(&d->html, "</section>\n");
    grid_free(&g);
    sbuf_free(&csv);
    return rc;
}

/* ---- figures ---------------------------------------------------------------------------------- */

static void base64(sbuf *out, const unsigned char *p, size_t n)
{
    static const char a[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)p[i] << 16 | (i + 1 < n ? (unsigned)p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
        char q[4] = {a[v >> 18 & 63], a[v >> 12 & 63], i + 1 < n ? a[v >> 6 & 63] : '=', i + 2 < n ? a[v & 63] : '='};
        sbuf_add(out, q, 4);
    }
}

static const char *const figure_ext[3] = {"svg", "png", "pdf"};

/* Draws fig as figures/<name>.svg, .png and .pdf (the PNG and PDF once report.html is written
 * when d->later_on: draw_later), numbers it, links the PNG from the Markdown and embeds the
 * SVG in the HTML as an image (so nothing of the SVG's own markup enters the page).  A figure
 * that cannot be drawn is a note in the report, not an error. */
static int emit_figure(doc *d, const plot_figure *fig, const char *name, const char *title, const char *caption)
{
    char path[4096];
    int later = d->later_on && later_add(d, fig, name, title);
    for (int f = 0; f < (later ? 1 : 3); f++) {
        snprintf(path, sizeof path, "%s/figures/%s.%s", d->o->out_dir, name, figure_ext[f]);
        int prc = plot_figure_draw(fig, path, (plot_format)f);
        if (prc != PLOT_OK) {
            char msg[512];
            snprintf(msg, sizeof msg, "figure %s: %s", name, plot_strerror(prc));
            problem(d, title, msg);
            if (later) { /* the SVG failed: nothing of the figure is drawn, as before */
                d->nlater--;
                free(d->later[d->nlater].fig);
                free(d->later[d->nlater].name);
                free(d->later[d->nlater].title);
            }
            return 0;
        }
    }
    int num = ++d->nfig;
    char anchor[32], head[320];
    snprintf(anchor, sizeof anchor, "figure-%d", num);
    snprintf(head, sizeof head, "Figure %d. %s", num, title);
    toc_entry(d, anchor, head);
    sbuf_addf(&d->md, "\n![Figure %d](figures/%s.png)\n\n**Figure %d.** ", num, name, num);
    report_md_escape(&d->md, title);
    sbuf_adds(&d->md, ". ");
    report_md_escape(&d->md, caption);
    sbuf_adds(&d->md, "\n");
    snprintf(path, sizeof path, "%s/figures/%s.svg", d->o->out_dir, name);
    FILE *svg = fopen(path, "rb");
    sbuf_addf(&d->html, "<figure id=\"%s\">\n<img alt=\"Figure %d\" src=\"", anchor, num);
    if (svg) {
        sbuf raw;
        sbuf_init(&raw);
        char chunk[8192];
        size_t got;
        while ((got = fread(chunk, 1, sizeof chunk, svg)) > 0)
            sbuf_add(&raw, chunk, got);
        fclose(svg);
        sbuf_adds(&d->html, "data:image/svg+xml;base64,");
        base64(&d->html, (const unsigned char *)sbuf_str(&raw), raw.len);
        sbuf_free(&raw);
    } else {
        sbuf_addf(&d->html, "figures/%s.svg", name);
    }
    sbuf_addf(&d->html, "\">\n<figcaption><b>Figure %d.</b> ", num);
    report_html_escape(&d->html, title);
    sbuf_adds(&d->html, ". ");
    report_html_escape(&d->html, caption);
    sbuf_adds(&d->html, "</figcaption>\n</figure>\n");
    if (later)
        d->later[d->nlater - 1].md_end = d->md.len;
    return 1;
}

typedef struct curve {
    char name[32];
    double x[1024], y[1024], sd[1024];
    size_t n;
    long pitchers, pitches;
} curve;

typedef struct fig_data {
    size_t npanel;
    char title[PLOT_MAX_PANELS][160], ylabel[PLOT_MAX_PANELS][64];
    curve cv[PLOT_MAX_PANELS][PLOT_MAX_SERIES];
    size_t ncv[PLOT_MAX_PANELS];
    char legend[PLOT_MAX_SERIES][32];
    long pitchers[PLOT_MAX_SERIES], pitches[PLOT_MAX_SERIES];
    size_t nlegend;
} fig_data;

static int draw_file_figure(sqlite3 *db, doc *d, const report_file *t, report_stats *stats, pl_err *err)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT panel, ylabel, series, pct, mean, sd, pitchers, pitches FROM \"%s\"", t->view);
    sqlite3_stmt *st;
    pl_err e;
    pl_clear(&e);
    if (db_prepare(db, sql, &st, &e)) {
        problem(d, t->title, e.msg);
        return PL_OK;
    }
    fig_data *fd = calloc(1, sizeof *fd);
    if (!fd) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOMEM, "out of memory for figures");
    }
    int s, dropped = 0;
    while ((s = sqlite3_step(st)) == SQLITE_ROW) {
        const char *panel = (const char *)sqlite3_column_text(st, 0);
        const char *series = (const char *)sqlite3_column_text(st, 2);
        if (!panel || !series)
            continue;
        size_t p = 0;
        while (p < fd->npanel && strcmp(fd->title[p], panel) != 0)
            p++;
        if (p == fd->npanel) {
            if (p == PLOT_MAX_PANELS) {
                dropped = 1;
                continue;
            }
            snprintf(fd->title[p], sizeof fd->title[p], "%s", panel);
            const char *yl = (const char *)sqlite3_column_text(st, 1);
            snprintf(fd->ylabel[p], sizeof fd->ylabel[p], "%s", yl ? yl : "");
            fd->npanel++;
        }
        size_t k = 0;
        while (k < fd->ncv[p] && strcmp(fd->cv[p][k].name, series) != 0)
            k++;
        if (k == fd->ncv[p]) {
            if (k == PLOT_MAX_SERIES) {
                dropped = 1;
                continue;
            }
            snprintf(fd->cv[p][k].name, sizeof fd->cv[p][k].name, "%s", series);
            fd->ncv[p]++;
        }
        size_t l = 0;
        while (l < fd->nlegend && strcmp(fd->legend[l], series) != 0)
            l++;
        if (l == fd->nlegend && l < PLOT_MAX_SERIES) {
            snprintf(fd->legend[l], sizeof fd->legend[l], "%s", series);
            fd->nlegend++;
        }
        if (l < PLOT_MAX_SERIES) {
            if (sqlite3_column_type(st, 6) != SQLITE_NULL && sqlite3_column_int64(st, 6) > fd->pitchers[l])
                fd->pitchers[l] = (long)sqlite3_column_int64(st, 6);
            if (sqlite3_column_type(st, 7) != SQLITE_NULL && sqlite3_column_int64(st, 7) > fd->pitches[l])
                fd->pitches[l] = (long)sqlite3_column_int64(st, 7);
        }
        curve *c = &fd->cv[p][k];
        if (c->n < sizeof c->x / sizeof c->x[0]) {
            c->x[c->n] = col_real(st, 3);
            c->y[c->n] = col_real(st, 4);
            c->sd[c->n] = col_real(st, 5);
            c->n++;
        }
    }
    sqlite3_finalize(st);
    if (s != SQLITE_DONE) {
        problem(d, t->title, sqlite3_errmsg(db));
        free(fd);
        return PL_OK;
    }
    if (dropped) {
        char msg[256];
        snprintf(msg, sizeof msg, "only the first %d panels and %d series are drawn", PLOT_MAX_PANELS, PLOT_MAX_SERIES);
        problem(d, t->title, msg);
    }
    if (fd->npanel == 0) {
        note(d, "empty", "No figure: no pitch-cycle curves in the database yet (`pitchlab compute` makes them).", 1);
        free(fd);
        return PL_OK;
    }
    plot_series series[PLOT_MAX_PANELS][PLOT_MAX_SERIES];
    plot_panel panels[PLOT_MAX_PANELS];
    for (size_t p = 0; p < fd->npanel; p++) {
        for (size_t k = 0; k < fd->ncv[p]; k++) {
            curve *c = &fd->cv[p][k];
            series[p][k] = (plot_series){c->name, c->x, c->y, c->sd, c->n};
        }
        panels[p] = (plot_panel){fd->title[p], fd->ylabel[p], series[p], fd->ncv[p]};
    }
    const char *legend[PLOT_MAX_SERIES];
    for (size_t l = 0; l < fd->nlegend; l++)
        legend[l] = fd->legend[l];
    plot_mark mk[PLOT_MAX_MARKS];
    char mlabel[PLOT_MAX_MARKS][16];
    size_t nm = 0;
    if (t->marks[0]) {
        snprintf(sql, sizeof sql, "SELECT series, label, pct FROM \"%s\"", t->marks);
        if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) == SQLITE_OK) {
            while (nm < PLOT_MAX_MARKS && sqlite3_step(st) == SQLITE_ROW) {
                const char *sname = (const char *)sqlite3_column_text(st, 0);
                int idx = -1;
                for (size_t l = 0; sname && l < fd->nlegend; l++)
                    if (!strcmp(fd->legend[l], sname))
                        idx = (int)l;
                if (idx < 0)
                    continue;
                const char *lb = (const char *)sqlite3_column_text(st, 1);
                snprintf(mlabel[nm], sizeof mlabel[nm], "%s", lb ? lb : "");
                mk[nm] = (plot_mark){mlabel[nm], col_real(st, 2), idx};
                nm++;
            }
            sqlite3_finalize(st);
        }
    }
    plot_figure fig = {"pitch cycle (%; FC = 0, MIR = 100)", panels, fd->npanel, legend, fd->nlegend, mk, nm,
                       nm ? "ticks above the x axis: mean MER and BR of each type" : NULL};
    /* Caption: what the lines and bands are, and how many pitchers and pitches. */
    sbuf cap;
    sbuf_init(&cap);
    if (t->caption.len)
        sbuf_addf(&cap, "%s ", sbuf_str(&t->caption));
    sbuf_adds(&cap, "Lines: group mean of each pitch type over the pitch cycle; bands: ± 1 SD over pitches");
    if (nm)
        sbuf_adds(&cap, "; ticks above the x axis: each type's mean MER and BR");
    long tq = 0;
    for (size_t l = 0; l < fd->nlegend; l++)
        tq += fd->pitches[l];
    if (tq) {
        sbuf_adds(&cap, ". n per type: ");
        for (size_t l = 0; l < fd->nlegend; l++)
            sbuf_addf(&cap, "%s%s %ld pitches of %ld pitchers", l ? ", " : "", fd->legend[l], fd->pitches[l],
                      fd->pitchers[l]);
        sbuf_addf(&cap, " (%ld pitches in all).", tq);
    } else {
        sbuf_adds(&cap, ".");
    }
    stats->figures += emit_figure(d, &fig, t->name, t->title, sbuf_str(&cap));
    sbuf_free(&cap);
    free(fd);
    return PL_OK;
}

/* ---- simulations ----------------------------------------------------------------------- */

/* A little-endian float64 BLOB into a new array of *n values (NULL when empty or odd). */
static double *blob_doubles(sqlite3_stmt *st, int col, size_t *n)
{
    /* A stored series (base/blob.h), or the raw float64 BLOB of an older database. */
    *n = db_column_series_count(st, col, 8);
    if (*n == 0 || *n == (size_t)-1)
        return NULL;
    double *v = malloc(*n * sizeof *v);
    if (v && db_column_series(st, col, *n, v) != BLOB_OK) {
        free(v);
        v = NULL;
    }
    return v;
}

#define REPORT_MAX_SIM_PANELS 6

/* Simulated beside measured angle of the latest simulations (Tables 14 and 16's curves), one
 * panel per simulated coordinate, in one figure. */
static int draw_simulations(sqlite3 *db, doc *d, const names *nm, report_stats *stats)
{
    if (!fit_plan_relation_exists(db, "simulation_coord"))
        return PL_OK;
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db,
                           "SELECT s.id, s.trial_id, c.coord, c.pearson_r, s.time_s, c.simulated, c.measured "
                           "FROM simulation_coord c JOIN simulation s ON s.id = c.simulation_id "
                           "ORDER BY s.id DESC, c.id LIMIT 24",
                           -1, &st, NULL) != SQLITE_OK)
        return PL_OK;
    double *arrays[REPORT_MAX_SIM_PANELS][3] = {{0}};
    plot_series series[REPORT_MAX_SIM_PANELS][2];
    plot_panel panels[REPORT_MAX_SIM_PANELS];
    char title[REPORT_MAX_SIM_PANELS][160];
    size_t np = 0;
    int angle_any = 0, trans_any = 0;
    while (np < REPORT_MAX_SIM_PANELS && sqlite3_step(st) == SQLITE_ROW) {
        long long sim = sqlite3_column_int64(st, 0), trial = sqlite3_column_int64(st, 1);
        const char *coord = (const char *)sqlite3_column_text(st, 2);
        double r = col_real(st, 3);
        size_t nt, ns, nmv;
        double *t = blob_doubles(st, 4, &nt), *sv = blob_doubles(st, 5, &ns), *mv = blob_doubles(st, 6, &nmv);
        if (coord && t && sv && mv && nt == ns && nt == nmv) {
            int angle = strncmp(coord, "trunk_", 6) != 0 || !strchr("xyz", coord[6]) || coord[7];
            for (size_t i = 0; angle && i < nt; i++) {
                sv[i] *= 57.29577951308232;
                mv[i] *= 57.29577951308232;
            }
            angle_any |= angle;
            trans_any |= !angle;
            arrays[np][0] = t;
            arrays[np][1] = sv;
            arrays[np][2] = mv;
            series[np][0] = (plot_series){"measured", t, mv, NULL, nt};
            series[np][1] = (plot_series){"simulated", t, sv, NULL, nt};
            char r_text[32];
            report_format_number(r_text, sizeof r_text, r);
            snprintf(title[np], sizeof title[np], "Simulation %lld, trial %lld: %s, r = %s", sim, trial,
                     name_label(nm, coord), r_text);
            panels[np] = (plot_panel){title[np], angle ? "deg" : "m", series[np], 2};
            np++;
        } else {
            free(t);
            free(sv);
            free(mv);
        }
    }
    sqlite3_finalize(st);
    if (np) {
        const char *legend[2] = {"measured", "simulated"};
        plot_figure fig = {"time (s)", panels, np, legend, 2, NULL, 0, NULL};
        char cap[512];
        snprintf(cap, sizeof cap,
                 "Each panel: one free coordinate of one of the latest %zu simulated coordinates (Table 7); the "
                 "measured angle and the forward simulation from the same initial state%s.",
                 np, trans_any && angle_any ? " (angles in deg, trunk translations in m)" : "");
        stats->figures += emit_figure(d, &fig, "simulations", "Forward simulations: simulated vs measured motion", cap);
    }
    for (size_t i = 0; i < np; i++)
        for (int k = 0; k < 3; k++)
            free(arrays[i][k]);
    return PL_OK;
}

/* ---- curve statistics over the pitch cycle --------------------------------------------- */

/* The latest two `pitchlab curve` runs, two figures each: the t curve with its RFT (and
 * permutation) thresholds and the RFT clusters' limits marked, and the two levels' mean
 * curves +/- SD. */
static int draw_curve_stats(sqlite3 *db, doc *d, report_stats *stats)
{
    if (!fit_plan_relation_exists(db, "curve_point"))
        return PL_OK;
    sqlite3_stmt *runs, *pts, *cls;
    if (sqlite3_prepare_v2(db,
                           "SELECT id, outcome, contrast, level_a, level_b, threshold_rft, two_tailed, threshold_perm, "
                           "fwhm_pct FROM curve ORDER BY id DESC LIMIT 2",
                           -1, &runs, NULL) != SQLITE_OK)
        return PL_OK;
    if (sqlite3_prepare_v2(db, "SELECT pct, t_value, mean_a, sd_a, mean_b, sd_b FROM curve_point WHERE curve_id = ?1 "
                               "ORDER BY point", -1, &pts, NULL) != SQLITE_OK) {
        sqlite3_finalize(runs);
        return PL_OK;
    }
    if (sqlite3_prepare_v2(db, "SELECT start_pct, end_pct, p_value FROM curve_cluster WHERE curve_id = ?1 "
                               "AND method = 'rft' ORDER BY ord", -1, &cls, NULL) != SQLITE_OK) {
        sqlite3_finalize(runs);
        sqlite3_finalize(pts);
        return PL_OK;
    }
    int rc = PL_OK;
    while (!rc && sqlite3_step(runs) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(runs, 0);
        char outcome[128], contrast[128], la[64], lb[64];
        snprintf(outcome, sizeof outcome, "%s", (const char *)sqlite3_column_text(runs, 1));
        snprintf(contrast, sizeof contrast, "%s", (const char *)sqlite3_column_text(runs, 2));
        snprintf(la, sizeof la, "%s", (const char *)sqlite3_column_text(runs, 3));
        snprintf(lb, sizeof lb, "%s", (const char *)sqlite3_column_text(runs, 4));
        double u = col_real(runs, 5), up = col_real(runs, 7), fwhm = col_real(runs, 8);
        int two = sqlite3_column_int(runs, 6), perm = isfinite(up);
        curve *cv = calloc(7, sizeof *cv);
        if (!cv) {
            problem(d, "Curve statistics over the pitch cycle", "out of memory drawing the curve figures");
            break;
        }
        sqlite3_bind_int64(pts, 1, id);
        size_t n = 0;
        while (sqlite3_step(pts) == SQLITE_ROW && n < 1024) {
            for (int k = 0; k < 7; k++)
                cv[k].x[n] = sqlite3_column_double(pts, 0);
            cv[0].y[n] = col_real(pts, 1);
            cv[1].y[n] = u;
            cv[2].y[n] = two ? -u : NAN;
            cv[3].y[n] = up;
            cv[4].y[n] = two ? -up : NAN;
            cv[5].y[n] = col_real(pts, 2);
            cv[5].sd[n] = col_real(pts, 3);
            cv[6].y[n] = col_real(pts, 4);
            cv[6].sd[n] = col_real(pts, 5);
            n++;
        }
        sqlite3_reset(pts);
        plot_mark marks[32];
        char labels[32][48];
        size_t nm = 0;
        sqlite3_bind_int64(cls, 1, id);
        while (sqlite3_step(cls) == SQLITE_ROW && nm + 2 <= 32) {
            snprintf(labels[nm], sizeof labels[nm], "cluster p = %.2g", col_real(cls, 2));
            marks[nm] = (plot_mark){labels[nm], sqlite3_column_double(cls, 0), -1};
            nm++;
            labels[nm][0] = '\0';
            marks[nm] = (plot_mark){labels[nm], sqlite3_column_double(cls, 1), -1};
            nm++;
        }
        sqlite3_reset(cls);
        /* t, then each threshold line once (the lower one in the same colour when two-tailed) */
        plot_series ts[5];
        const char *tleg[3] = {"t", "RFT threshold", "permutation threshold"};
        size_t nts = 0;
        ts[nts++] = (plot_series){"t", cv[0].x, cv[0].y, NULL, n};
        ts[nts++] = (plot_series){"RFT threshold", cv[1].x, cv[1].y, NULL, n};
        if (perm)
            ts[nts++] = (plot_series){"permutation threshold", cv[3].x, cv[3].y, NULL, n};
        plot_panel tp = {contrast, "t", ts, nts};
        plot_figure fig = {"% of the pitch cycle", &tp, 1, tleg, perm ? 3 : 2, marks, nm, NULL};
        char title[400], name[96], cap[700];
        snprintf(title, sizeof title, "Curve %lld: t of %s for %s over the pitch cycle", id, contrast, outcome);
        snprintf(name, sizeof name, "curve_%lld_t", id);
        snprintf(cap, sizeof cap,
                 "The mixed model's t of %s at each cycle point (Table 9, run %lld), the %s family-wise "
                 "threshold of random field theory (FWHM %.3g %% of the cycle)%s; the marks on the cycle axis are where "
                 "each RFT cluster starts and ends, with its p.%s",
                 contrast, id, two ? "two-tailed" : "one-tailed", fwhm, perm ? " and the permutation threshold" : "",
                 two ? " Only the upper thresholds are drawn; the lower ones are their negatives." : "");
        stats->figures += emit_figure(d, &fig, name, title, cap);
        plot_series ms[2] = {{la, cv[5].x, cv[5].y, cv[5].sd, n}, {lb, cv[6].x, cv[6].y, cv[6].sd, n}};
        const char *mleg[2] = {la, lb};
        plot_panel mp = {"mean +/- SD by level", outcome, ms, 2};
        plot_figure mfig = {"% of the pitch cycle", &mp, 1, mleg, 2, marks, nm, NULL};
        snprintf(title, sizeof title, "Curve %lld: %s by level, mean +/- SD", id, outcome);
        snprintf(name, sizeof name, "curve_%lld_means", id);
        snprintf(cap, sizeof cap, "Mean +/- SD of %s over the trials of %s and of %s at each cycle point (run %lld), "
                                  "with the RFT clusters' limits marked.", outcome, la, lb, id);
        stats->figures += emit_figure(d, &mfig, name, title, cap);
        free(cv);
    }
    sqlite3_finalize(runs);
    sqlite3_finalize(pts);
    sqlite3_finalize(cls);
    return rc;
}

/* Residual diagnostics of the newest fits with stored residuals (fit --residuals, table
 * fit_obs): per fit one figure of residual against fitted value (binned means with an SD
 * band, and zero) and one normal QQ plot of the standardized residuals against the identity
 * line (stats/lmmstat.h computes both). */
#define REPORT_MAX_RESID_FITS 4
#define REPORT_RESID_BINS 25
#define REPORT_QQ_POINTS 400

static int draw_residuals(sqlite3 *db, doc *d, report_stats *stats)
{
    const char *sql = db_query_text("sql/queries/report_residuals.sql");
    if (!sql || !fit_plan_relation_exists(db, "fit_obs"))
        return PL_OK;
    sqlite3_stmt *fits = NULL, *rows = NULL;
    const char *tail = NULL;
    if (sqlite3_prepare_v2(db, sql, -1, &fits, &tail) != SQLITE_OK ||
        sqlite3_prepare_v2(db, tail, -1, &rows, NULL) != SQLITE_OK) {
        sqlite3_finalize(fits);
        return PL_OK;
    }
    sqlite3_bind_int(fits, 1, REPORT_MAX_RESID_FITS);
    while (sqlite3_step(fits) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(fits, 0);
        const char *label = (const char *)sqlite3_column_text(fits, 1);
        const char *ftext = (const char *)sqlite3_column_text(fits, 2);
        size_t n = 0, cap = 1024;
        double *fv = malloc(cap * sizeof *fv), *rv = malloc(cap * sizeof *rv);
        sqlite3_bind_int64(rows, 1, id);
        while (fv && rv && sqlite3_step(rows) == SQLITE_ROW) {
            if (n == cap) {
                cap *= 2;
                double *a = realloc(fv, cap * sizeof *fv);
                if (a)
                    fv = a;
                double *b = a ? realloc(rv, cap * sizeof *rv) : NULL;
                if (b)
                    rv = b;
                if (!a || !b) { /* out of memory: this fit's figures are left out */
                    n = 0;
                    break;
                }
            }
            fv[n] = sqlite3_column_double(rows, 0);
            rv[n] = sqlite3_column_double(rows, 1);
            n++;
        }
        sqlite3_reset(rows);
        double bx[REPORT_RESID_BINS], by[REPORT_RESID_BINS], bsd[REPORT_RESID_BINS], zero[REPORT_RESID_BINS];
        double th[REPORT_QQ_POINTS], sm[REPORT_QQ_POINTS];
        size_t nb = 0, nq = 0;
        char title[700], name[96], cap_text[900];
        if (n >= 2 && stats_lmmstat_binned_residuals(fv, rv, n, REPORT_RESID_BINS, bx, by, bsd, &nb) == STATS_LMM_OK) {
            for (size_t i = 0; i < nb; i++)
                zero[i] = 0;
            plot_series series[2] = {{"mean residual +/- SD", bx, by, bsd, nb}, {"zero", bx, zero, NULL, nb}};
            plot_panel panel = {"residual per bin of fitted values", "outcome units", series, 2};
            const char *legend[2] = {"mean residual +/- SD", "zero"};
            plot_figure fig = {"fitted value", &panel, 1, legend, 2, NULL, 0, NULL};
            snprintf(title, sizeof title, "Fit %lld%s%s: residuals against fitted values", id, *label ? " " : "", label);
            snprintf(cap_text, sizeof cap_text,
                     "%s; the %zu rows sorted by fitted value in %zu bins of equal count, each bin's mean residual "
                     "with its SD (a trend or a funnel says the model misses something).", ftext, n, nb);
            snprintf(name, sizeof name, "fit_%lld_residuals", id);
            stats->figures += emit_figure(d, &fig, name, title, cap_text);
        }
        if (n >= 2 && stats_lmmstat_qq(rv, n, REPORT_QQ_POINTS, th, sm, &nq) == STATS_LMM_OK) {
            plot_series series[2] = {{"standardized residuals", th, sm, NULL, nq}, {"normal", th, th, NULL, nq}};
            plot_panel panel = {"standardized residual against normal quantile", "SD", series, 2};
            const char *legend[2] = {"standardized residuals", "normal"};
            plot_figure fig = {"normal quantile", &panel, 1, legend, 2, NULL, 0, NULL};
            snprintf(title, sizeof title, "Fit %lld%s%s: normal QQ plot of the residuals", id, *label ? " " : "", label);
            snprintf(cap_text, sizeof cap_text,
                     "%s; %zu quantiles of the standardized residuals against the normal ones (points off the line "
                     "are tails heavier or lighter than normal).", ftext, nq);
            snprintf(name, sizeof name, "fit_%lld_qq", id);
            stats->figures += emit_figure(d, &fig, name, title, cap_text);
        }
        free(fv);
        free(rv);
    }
    sqlite3_finalize(fits);
    sqlite3_finalize(rows);
    return PL_OK;
}

/* ---- the study plan ---------------------------------------------------------------------- */

static void plan_section(sqlite3 *db, doc *d, const report_file *files, size_t nfiles, report_stats *stats)
{
    grid g;
    memset(&g, 0, sizeof g);
    grid_add_col(&g, NULL, "Step");
    grid_add_col(&g, NULL, "Model");
    grid_add_col(&g, NULL, "View");
    grid_add_col(&g, NULL, "Rows used");
    grid_add_col(&g, NULL, "Fitted");
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "SELECT n_used, created_at, converged FROM fit WHERE label = ?1 ORDER BY id DESC LIMIT 1",
                           -1, &st, NULL) != SQLITE_OK)
        return;
    for (size_t i = 0; i < nfiles; i++)
        for (size_t k = 0; k < files[i].nsteps; k++) {
            const fit_plan_step *s = &files[i].steps[k];
            long r = grid_add_row(&g);
            if (r < 0)
                break;
            char buf[700];
            grid_set(&g, (size_t)r, 0, s->label);
            if (s->compare)
                snprintf(buf, sizeof buf, "%s ~ %s + (1 | %s)", s->outcome, s->by, s->group);
            else
                snprintf(buf, sizeof buf, "%s", s->formula);
            grid_set(&g, (size_t)r, 1, buf);
            grid_set(&g, (size_t)r, 2, s->view);
            sqlite3_bind_text(st, 1, s->label, -1, SQLITE_STATIC);
            if (sqlite3_step(st) == SQLITE_ROW) {
                stats->fits++;
                snprintf(buf, sizeof buf, "%lld", sqlite3_column_int64(st, 0));
                grid_set(&g, (size_t)r, 3, buf);
                snprintf(buf, sizeof buf, "%s%s", sqlite3_column_text(st, 1) ? (const char *)sqlite3_column_text(st, 1) : "",
                         sqlite3_column_int(st, 2) ? "" : " (not converged)");
                grid_set(&g, (size_t)r, 4, buf);
            } else {
                char why[256];
                grid_set(&g, (size_t)r, 3, "-");
                if (step_unfittable(db, s, why, sizeof why)) {
                    snprintf(buf, sizeof buf, "cannot be fitted: %s", why);
                    grid_set(&g, (size_t)r, 4, buf);
                } else {
                    grid_set(&g, (size_t)r, 4, "not fitted: run pitchlab fit --plan");
                }
            }
            sqlite3_reset(st);
        }
    sqlite3_finalize(st);
    toc_entry(d, "plan", "Study plan: the fits behind the tables");
    sbuf_adds(&d->md, "\n## Study plan: the fits behind the tables\n");
    sbuf_adds(&d->html, "<section class=\"table\" id=\"plan\">\n<h2>Study plan: the fits behind the tables</h2>\n");
    render_md(&g, &d->md);
    render_html(&g, &d->html);
    note(d, "note",
         "Every step is a linear mixed model (REML, Satterthwaite df) fitted once by `pitchlab fit --plan` and stored "
         "under its label; the report reads the latest fit of each label.  Rows used: pitches without a missing value.",
         0);
    sbuf_adds(&d->html, "</section>\n");
    grid_free(&g);
}

/* ---- read-only ---------------------------------------------------------------------------- */

/* While the report runs, any change to the main database is refused: the report reads, and
 * its views and scratch tables live in the temp schema. */
static int deny_main_writes(void *ctx, int action, const char *a, const char *b, const char *db_name, const char *trigger)
{
    (void)ctx;
    (void)a;
    (void)b;
    (void)trigger;
    switch (action) {
    case SQLITE_INSERT: case SQLITE_UPDATE: case SQLITE_DELETE: case SQLITE_CREATE_TABLE: case SQLITE_CREATE_VIEW:
    case SQLITE_CREATE_INDEX: case SQLITE_CREATE_TRIGGER: case SQLITE_DROP_TABLE: case SQLITE_DROP_VIEW:
    case SQLITE_DROP_INDEX: case SQLITE_DROP_TRIGGER: case SQLITE_ALTER_TABLE: case SQLITE_REINDEX:
        return db_name && strcmp(db_name, "main") == 0 ? SQLITE_DENY : SQLITE_OK;
    case SQLITE_ATTACH: case SQLITE_DETACH:
        return SQLITE_DENY;
    default:
        return SQLITE_OK;
    }
}

/* ---- the whole report -------------------------------------------------------------------------- */

static const char *const css =
    "body{font-family:'DejaVu Sans',Arial,sans-serif;max-width:1200px;margin:2em auto;font-size:14px;color:#111}"
    "h1{font-size:1.6em}h2{font-size:1.15em;margin:1.6em 0 .4em}"
    "table{border-collapse:collapse;margin:.5em 0;font-size:.9em}"
    "td,th{border-top:1px solid #999;border-bottom:1px solid #999;padding:2px 7px;text-align:right;vertical-align:top;"
    "white-space:nowrap}th{background:#f0f0f0;font-weight:600;text-align:center;white-space:normal}"
    "td.row{text-align:left;white-space:normal;min-width:8em}"
    ".note,.empty,.problem{color:#444;font-size:.85em;max-width:60em}.problem{color:#8a1c00}"
    "figure{margin:1.2em 0}figure img{width:100%;height:auto}figcaption{font-size:.85em;max-width:70em}"
    "nav.toc ol{columns:2}"
    "@page{size:A4 landscape;margin:11mm 11mm 14mm;@bottom-right{content:counter(page) \" / \" counter(pages);font-size:8pt;color:#555}}"
    "@media print{body{max-width:none;margin:0;font-size:9pt}nav.toc{break-after:page}"
    "section.table{break-inside:avoid;page-break-inside:avoid}table{break-inside:avoid}tbody{break-inside:avoid}"
    "thead{display:table-header-group}"
    "figure{break-inside:avoid;page-break-inside:avoid;break-before:page}h2#figures{break-before:page}"
    "h2#figures+figure{break-before:avoid}"
    "figure img{width:auto;max-width:100%;max-height:158mm}}";

/* What running the report's files in order keeps: the names (loaded once report_name
 * exists), whether the figures' heading is written, and the `-- once:` views made tables
 * (fit_plan_materialize), restored at the end. */
typedef struct file_run {
    names *nm;
    int names_loaded, figures_started;
    size_t nonce;
    const char *once_name[REPORT_MAX_ONCE_ALL];
    char *once_sql[REPORT_MAX_ONCE_ALL];
} file_run;

/* Runs one file's SQL (its views on this connection) and writes its table or figure into d. */
static int run_file(sqlite3 *db, doc *d, const report_file *t, file_run *fr, report_stats *st, pl_err *err)
{
    pl_err e;
    pl_clear(&e);
    int erc = fit_plan_exec_temp(db, t->sql, t->path, &e);
    for (size_t k = 0; !erc && k < t->nonce && fr->nonce < REPORT_MAX_ONCE_ALL; k++)
        if (fit_plan_materialize(db, t->once[k], &fr->once_sql[fr->nonce]))
            fr->once_name[fr->nonce++] = t->once[k];
    if (fr->nm && !fr->names_loaded && fit_plan_relation_exists(db, "report_name")) {
        names_load(db, fr->nm);
        fr->names_loaded = 1;
    }
    if (t->kind == FILE_FIGURE && !fr->figures_started) {
        sbuf_adds(&d->md, "\n## Figures\n");
        sbuf_adds(&d->html, "<h2 id=\"figures\">Figures</h2>\n");
        fr->figures_started = 1;
    }
    if (erc) {
        problem(d, t->kind == FILE_HELPER ? t->path : t->title, e.msg);
        return PL_OK;
    }
    if (t->kind == FILE_TABLE)
        return emit_table(db, d, t, fr->nm, st, err);
    if (t->kind == FILE_FIGURE)
        return draw_file_figure(db, d, t, st, err);
    return PL_OK;
}

static void once_restore(sqlite3 *db, file_run *fr)
{
    while (fr->nonce > 0) {
        fr->nonce--;
        fit_plan_unmaterialize(db, fr->once_name[fr->nonce], fr->once_sql[fr->nonce]);
    }
}

/* The figure files drawn on a second connection to the same database, in a thread: the
 * helper files before `split` (their views), then every file from split on, into a
 * document of their own; problems go to a buffer printed after the join. */
typedef struct figure_job {
    pthread_t tid;
    char *path;
    const report_file *files;
    size_t nf, split;
    report_options o;
    char *msg_text;
    size_t msg_len;
    doc d;
    file_run fr;
    report_stats st;
    pl_err err;
    int rc, opened;
} figure_job;

static void *figures_run(void *arg)
{
    figure_job *j = arg;
    sqlite3 *db = NULL;
    j->opened = db_open(j->path, DB_OPEN_READONLY, &db, &j->err) == PL_OK;
    pl_clear(&j->err); /* not opened: the figures are drawn on the caller's connection instead */
    if (j->opened) {
        sqlite3_set_authorizer(db, deny_main_writes, NULL);
        for (size_t i = 0; !j->rc && i < j->nf; i++)
            if (i >= j->split || j->files[i].kind == FILE_HELPER)
                j->rc = run_file(db, &j->d, &j->files[i], &j->fr, &j->st, &j->err);
        once_restore(db, &j->fr);
        sqlite3_set_authorizer(db, NULL, NULL);
        db_close(db);
    }
    if (j->o.msg)
        fclose(j->o.msg);
    return NULL;
}

/* Frees what figures_start allocated for the job (its message text, document buffers and
 * database path); the job's thread has ended or never started. */
static void figure_job_release(figure_job *j)
{
    free(j->msg_text);
    sbuf_free(&j->d.md);
    sbuf_free(&j->d.html);
    sbuf_free(&j->d.toc_md);
    sbuf_free(&j->d.toc_html);
    later_free(&j->d);
    free(j->path);
}

/* Starts the job when there are figure files after split and the database is a file this
 * connection has no open transaction on (so a second connection reads the same rows);
 * returns 0 (draw them here) otherwise. */
static int figures_start(figure_job *j, sqlite3 *db, const report_file *files, size_t nf, size_t split,
                         const report_options *o)
{
    memset(j, 0, sizeof *j);
    const char *path = sqlite3_db_filename(db, "main");
    int figures = 0;
    for (size_t i = split; i < nf; i++)
        figures |= files[i].kind == FILE_FIGURE;
    if (!figures || !path || !*path || !sqlite3_get_autocommit(db) || !(j->path = strdup(path)))
        return 0;
    j->files = files;
    j->nf = nf;
    j->split = split;
    j->o = *o;
    j->o.echo = NULL;
    j->o.msg = o->msg ? open_memstream(&j->msg_text, &j->msg_len) : NULL;
    j->d.o = &j->o;
    j->d.later_on = !o->no_pdf;
    sbuf_init(&j->d.md);
    sbuf_init(&j->d.html);
    sbuf_init(&j->d.toc_md);
    sbuf_init(&j->d.toc_html);
    pl_clear(&j->err);
    if ((o->msg && !j->o.msg) || pthread_create(&j->tid, NULL, figures_run, j) != 0) {
        if (j->o.msg)
            fclose(j->o.msg);
        figure_job_release(j);
        return 0;
    }
    return 1;
}

/* Waits for the job and appends its document, figure count, statistics and messages to the
 * main ones; returns its error code.  *opened: 0 when the second connection could not be
 * opened (nothing was drawn). */
static int figures_join(figure_job *j, doc *d, file_run *fr, report_stats *st, const report_options *o, int *opened)
{
    pthread_join(j->tid, NULL);
    *opened = j->opened;
    if (o->msg && j->msg_text && j->msg_len)
        fwrite(j->msg_text, 1, j->msg_len, o->msg);
    size_t md_base = d->md.len;
    sbuf_add(&d->md, sbuf_str(&j->d.md), j->d.md.len);
    sbuf_add(&d->html, sbuf_str(&j->d.html), j->d.html.len);
    for (size_t i = 0; i < j->d.nlater; i++) {
        later_figure *l = &j->d.later[i];
        if (d->nlater == d->later_cap) {
            size_t cap = d->later_cap ? 2 * d->later_cap : 16;
            later_figure *nl = realloc(d->later, cap * sizeof *nl);
            if (!nl) { /* out of memory: report_write says so */
                d->md.failed = 1;
                break;
            }
            d->later = nl;
            d->later_cap = cap;
        }
        d->later[d->nlater] = *l;
        d->later[d->nlater++].md_end = md_base + l->md_end;
        l->fig = NULL;
        l->name = l->title = NULL;
    }
    sbuf_add(&d->toc_md, sbuf_str(&j->d.toc_md), j->d.toc_md.len);
    sbuf_add(&d->toc_html, sbuf_str(&j->d.toc_html), j->d.toc_html.len);
    if (sbuf_failed(&j->d.md) || sbuf_failed(&j->d.html) || sbuf_failed(&j->d.toc_md) || sbuf_failed(&j->d.toc_html))
        d->md.failed = 1; /* out of memory: report_write says so */
    d->nfig += j->d.nfig;
    fr->figures_started |= j->fr.figures_started;
    st->figures += j->st.figures;
    st->tables += j->st.tables;
    st->tables_empty += j->st.tables_empty;
    st->fits += j->st.fits;
    figure_job_release(j);
    return j->rc;
}

typedef struct print_job {
    pthread_t tid;
    pdf_printer *printer;
    char in[4096], out[4096], why[512];
    int rc; /* a PDF_ code once run, -1 before */
} print_job;

static void *print_run(void *arg)
{
    print_job *j = arg;
    j->rc = pdf_printer_print(j->printer, j->in, j->out, j->why, sizeof j->why);
    j->printer = NULL;
    return NULL;
}

/* Draws the queued PNG and PDF files (the SVGs are drawn and in the page).  A file that
 * cannot be written is reported on o->msg, as a figure that cannot be drawn is, and as a
 * note below its figure in report.md; report.html and report.pdf show the figure, whose
 * SVG they hold.  With such notes, *with_notes is md (the report.md written, whose first
 * prefix bytes precede d->md) with them, and the count of notes is returned; else 0. */
static int draw_later(doc *d, const sbuf *md, size_t prefix, sbuf *with_notes)
{
    int nnotes = 0;
    size_t copied = 0; /* bytes of md already in with_notes */
    char path[4096];
    for (size_t i = 0; i < d->nlater; i++) {
        const later_figure *l = &d->later[i];
        for (int f = 1; f < 3; f++) {
            snprintf(path, sizeof path, "%s/figures/%s.%s", d->o->out_dir, l->name, figure_ext[f]);
            int prc = plot_figure_draw(l->fig, path, (plot_format)f);
            if (prc == PLOT_OK)
                continue;
            char msg[512];
            snprintf(msg, sizeof msg, "figure %s: %s", l->name, plot_strerror(prc));
            if (d->o->msg)
                fprintf(d->o->msg, "report: %s: %s\n", l->title, msg);
            size_t at = prefix + l->md_end;
            if (at > md->len)
                at = md->len;
            if (at > copied) {
                sbuf_add(with_notes, sbuf_str(md) + copied, at - copied);
                copied = at;
            }
            sbuf_adds(with_notes, "\n> ");
            report_md_escape(with_notes, msg);
            sbuf_adds(with_notes, "\n");
            nnotes++;
            break;
        }
    }
    if (nnotes)
        sbuf_add(with_notes, sbuf_str(md) + copied, md->len - copied);
    return nnotes;
}

int report_write(sqlite3 *db, const report_options *o, report_stats *st, pl_err *err)
{
    memset(st, 0, sizeof *st);
    char figdir[4096];
    snprintf(figdir, sizeof figdir, "%s/figures", o->out_dir);
    if ((mkdir(o->out_dir, 0777) != 0 && errno != EEXIST) || (mkdir(figdir, 0777) != 0 && errno != EEXIST))
        return pl_fail(err, PL_EIO, "%s: %s", o->out_dir, strerror(errno));
    size_t nfiles = 0;
    for (size_t i = 0; i < embedded_sql_count; i++)
        nfiles += strncmp(embedded_sql_files[i].name, "reports/", 8) == 0;
    report_file *files = calloc(nfiles ? nfiles : 1, sizeof *files);
    names *nm = calloc(1, sizeof *nm);
    if (!files || !nm) {
        free(files);
        free(nm);
        return pl_fail(err, PL_ENOMEM, "out of memory for the report");
    }
    /* Chromium starts now and waits for the page: its start-up (about 1.6 CPU-s) overlaps the
     * tables and figures instead of following them (pdf.h). */
    pdf_printer *printer = o->no_pdf ? NULL : pdf_printer_start();
    int rc = PL_OK;
    size_t nf = 0;
    for (size_t i = 0; !rc && i < embedded_sql_count; i++)
        if (strncmp(embedded_sql_files[i].name, "reports/", 8) == 0)
            rc = parse_file(&embedded_sql_files[i], &files[nf++], err);

    doc d = {.o = o, .later_on = !o->no_pdf};
    sbuf_init(&d.md);
    sbuf_init(&d.html);
    sbuf_init(&d.toc_md);
    sbuf_init(&d.toc_html);
    sqlite3_set_authorizer(db, deny_main_writes, NULL);
    progress bar;
    progress_start(&bar, o->progress ? o->msg : NULL, "report", nf);
    file_run fr = {.nm = nm};
    /* The figure files after the last table read no fits: a second connection draws them
     * while this one writes the tables (figures_start), and its part of the document follows
     * the tables' as before. */
    size_t split = 0;
    for (size_t i = 0; i < nf; i++)
        if (files[i].kind == FILE_TABLE)
            split = i + 1;
    figure_job job;
    int parallel = !rc && figures_start(&job, db, files, nf, split, o);
    size_t upto = parallel ? split : nf;
    for (size_t i = 0; !rc && i < upto; i++) {
        rc = run_file(db, &d, &files[i], &fr, st, err);
        progress_update(&bar, i + 1, 0);
    }
    if (parallel) {
        int opened, wrc = figures_join(&job, &d, &fr, st, o, &opened);
        if (!rc && wrc)
            rc = pl_fail(err, wrc, "%s", job.err.msg);
        for (size_t i = split; !rc && !opened && i < nf; i++)
            rc = run_file(db, &d, &files[i], &fr, st, err);
        progress_update(&bar, nf, 0);
    }
    progress_end(&bar);
    if (!rc) {
        if (!fr.figures_started) {
            sbuf_adds(&d.md, "\n## Figures\n");
            sbuf_adds(&d.html, "<h2 id=\"figures\">Figures</h2>\n");
        }
        rc = draw_simulations(db, &d, nm, st);
    }
    if (!rc)
        rc = draw_residuals(db, &d, st);
    if (!rc)
        rc = draw_curve_stats(db, &d, st);
    if (!rc)
        plan_section(db, &d, files, nf, st);
    once_restore(db, &fr);
    sqlite3_set_authorizer(db, NULL, NULL);

    sbuf md, html;
    sbuf_init(&md);
    sbuf_init(&html);
    char now[32];
    db_now(now, sizeof now);
    sbuf_addf(&md, "# pitchlab report\n\nGenerated %s from the database by pitchlab.\n\n## Contents\n\n%s%s", now,
              sbuf_str(&d.toc_md), sbuf_str(&d.md));
    sbuf_addf(&html,
              "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>pitchlab report</title>\n"
              "<style>%s</style>\n</head>\n<body>\n<h1>pitchlab report</h1>\n<p>Generated %s from the database by "
              "pitchlab.</p>\n<nav class=\"toc\">\n<h2>Contents</h2>\n<ol>\n%s</ol>\n</nav>\n%s</body>\n</html>\n",
              css, now, sbuf_str(&d.toc_html), sbuf_str(&d.html));
    if (!rc && (sbuf_failed(&md) || sbuf_failed(&html) || sbuf_failed(&d.md) || sbuf_failed(&d.html)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory writing the report");
    if (!rc)
        rc = write_text(o->out_dir, "report.md", &md, err);
    if (!rc)
        rc = write_text(o->out_dir, "report.html", &html, err);
    /* Chromium prints report.html in a thread while this one draws the figures' PNG and PDF
     * files, which the page does not use (its figures are the SVGs). */
    print_job pj = {.printer = printer, .rc = -1};
    printer = NULL;
    int printing = 0;
    if (!rc && !o->no_pdf) {
        snprintf(pj.in, sizeof pj.in, "%s/report.html", o->out_dir);
        snprintf(pj.out, sizeof pj.out, "%s/report.pdf", o->out_dir);
        printing = pthread_create(&pj.tid, NULL, print_run, &pj) == 0;
        if (!printing)
            print_run(&pj);
    } else {
        pdf_printer_free(pj.printer);
    }
    size_t prefix = md.len - d.md.len;
    sbuf notes;
    sbuf_init(&notes);
    int nlate = draw_later(&d, &md, prefix, &notes);
    if (printing)
        pthread_join(pj.tid, NULL);
    if (pj.rc >= 0) {
        st->pdf = pj.rc == PDF_OK;
        if (pj.rc != PDF_OK && o->msg)
            fprintf(o->msg, "report: report.pdf not written: %s\n", pj.why);
    }
    if (nlate && sbuf_failed(&notes) && !rc)
        rc = pl_fail(err, PL_ENOMEM, "out of memory writing the report");
    else if (nlate && !rc)
        rc = write_text(o->out_dir, "report.md", &notes, err);
    sbuf_free(&notes);
    later_free(&d);
    sbuf_free(&md);
    sbuf_free(&html);
    sbuf_free(&d.md);
    sbuf_free(&d.html);
    sbuf_free(&d.toc_md);
    sbuf_free(&d.toc_html);
    for (size_t i = 0; i < nf; i++)
        file_free(&files[i]);
    free(files);
    names_free(nm);
    free(nm);
    return rc;
}
