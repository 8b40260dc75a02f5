/* plot.c - see plot.h.  Axes, ticks, labels and the legend are PLplot's; this file only
 * chooses ranges and colours and turns the series into lines and filled bands. */
#include "plot.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const plot_messages[PLOT_NSTATUS] = {
    [PLOT_OK] = "success",
    [PLOT_EARG] = "nothing to plot (no series, a missing array, too many series, or no finite point)",
    [PLOT_EDEVICE] = "PLplot has no driver for this format (install plplot-driver-cairo)",
    [PLOT_EIO] = "the figure file was not written",
};

const char *plot_strerror(int status)
{
    if (status < 0 || status >= PLOT_NSTATUS)
        return "unknown plot status";
    return plot_messages[status];
}

/* Colour-blind-safe palette (Okabe & Ito 2008), as RGB. */
static const int palette[PLOT_MAX_SERIES][3] = {{0, 114, 178}, {213, 94, 0},   {0, 158, 115}, {204, 121, 167},
                                                {230, 159, 0}, {86, 180, 233}, {240, 228, 66}, {0, 0, 0}};

/* Colour map 0 slots: 0 background, 1 foreground, 2 grey, 3.. the series. */
enum { COL_BG = 0, COL_FG = 1, COL_GREY = 2, COL_SERIES = 3 };

/* The data range of a panel, padded 5 % above and below, and below that room for one row of
 * event ticks per legend entry (so the ticks never sit on a curve). */
static int range(const plot_panel *p, size_t nrows, double *x0, double *x1, double *y0, double *y1, double *tick)
{
    *x0 = *y0 = INFINITY;
    *x1 = *y1 = -INFINITY;
    for (size_t k = 0; k < p->nseries; k++) {
        const plot_series *q = &p->series[k];
        for (size_t i = 0; i < q->n; i++) {
            double sd = q->sd && isfinite(q->sd[i]) ? q->sd[i] : 0;
            if (!isfinite(q->x[i]) || !isfinite(q->y[i]))
                continue;
            *x0 = fmin(*x0, q->x[i]);
            *x1 = fmax(*x1, q->x[i]);
            *y0 = fmin(*y0, q->y[i] - sd);
            *y1 = fmax(*y1, q->y[i] + sd);
        }
    }
    if (!isfinite(*x0) || !isfinite(*y0))
        return -1;
    if (*x1 <= *x0)
        *x1 = *x0 + 1;
    double span = *y1 - *y0;
    if (span <= 0)
        span = fabs(*y0) > 0 ? fabs(*y0) * 0.2 : 1;
    *y0 -= span * 0.05;
    *y1 += span * 0.05;
    *tick = span * 0.035;
    *y0 -= *tick * (double)nrows + span * 0.01;
    return 0;
}

/* Draws the band of one run of finite points [a, b). */
static void band(const plot_series *p, size_t a, size_t b)
{
    size_t n = b - a;
    if (n < 2 || !p->sd)
        return;
    PLFLT *x = malloc(2 * n * sizeof *x), *y = malloc(2 * n * sizeof *y);
    if (x && y) {
        for (size_t i = 0; i < n; i++) {
            x[i] = p->x[a + i];
            y[i] = p->y[a + i] + p->sd[a + i];
            x[2 * n - 1 - i] = p->x[a + i];
            y[2 * n - 1 - i] = p->y[a + i] - p->sd[a + i];
        }
        plfill((PLINT)(2 * n), x, y);
    }
    free(x);
    free(y);
}

/* The band's edges as thin lines in the series' colour, so overlapping bands stay apart. */
static void edges(const plot_series *p, size_t a, size_t b)
{
    size_t n = b - a;
    if (n < 2 || !p->sd)
        return;
    PLFLT *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    if (x && y) {
        plwidth(0.6);
        for (int side = -1; side <= 1; side += 2) {
            for (size_t i = 0; i < n; i++) {
                x[i] = p->x[a + i];
                y[i] = p->y[a + i] + side * p->sd[a + i];
            }
            plline((PLINT)n, x, y);
        }
        plwidth(1.0);
    }
    free(x);
    free(y);
}

static int finite_point(const plot_series *p, size_t i)
{
    return isfinite(p->x[i]) && isfinite(p->y[i]) && (!p->sd || isfinite(p->sd[i]));
}

static void draw_series(const plot_series *p, int colour)
{
    size_t i = 0;
    while (i < p->n) {
        while (i < p->n && !finite_point(p, i))
            i++;
        size_t a = i;
        while (i < p->n && finite_point(p, i))
            i++;
        if (i - a < 2)
            continue;
        plcol0(colour + 100);
        band(p, a, i);
        plcol0(colour);
        edges(p, a, i);
        plwidth(2.0);
        PLFLT *x = malloc((i - a) * sizeof *x), *y = malloc((i - a) * sizeof *y);
        if (x && y) {
            for (size_t k = a; k < i; k++) {
                x[k - a] = p->x[k];
                y[k - a] = p->y[k];
            }
            plline((PLINT)(i - a), x, y);
        }
        free(x);
        free(y);
        plwidth(1.0);
    }
}

static int legend_index(const plot_figure *f, const char *name)
{
    for (size_t k = 0; name && k < f->nlegend; k++)
        if (f->legend[k] && !strcmp(f->legend[k], name))
            return (int)k;
    return -1;
}

static void draw_panel(const plot_figure *f, const plot_panel *p)
{
    double x0, x1, y0, y1, tick;
    size_t rows = f->nmarks ? f->nlegend : 0;
    if (range(p, rows, &x0, &x1, &y0, &y1, &tick) != 0)
        return;
    pladv(0);
    plvpor(0.15, 0.96, 0.16, 0.88);
    plwind(x0, x1, y0, y1);
    plcol0(COL_FG);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(f->xlabel ? f->xlabel : "", "", "");
    /* The unit goes with the title ("Elbow flexion (deg)"): a rotated y label would collide
     * with the tick labels of a small panel.  A long title is set smaller to stay in its cell. */
    char title[256];
    if (p->ylabel && *p->ylabel)
        snprintf(title, sizeof title, "%s (%s)", p->title ? p->title : "", p->ylabel);
    else
        snprintf(title, sizeof title, "%s", p->title ? p->title : "");
    size_t tl = strlen(title);
    plschr(0, tl > 40 ? 40.0 / (double)tl : 1.0);
    plmtex("t", 1.2, 0.5, 0.5, title);
    plschr(0, 1.0);
    for (size_t k = 0; k < p->nseries; k++) {
        int c = legend_index(f, p->series[k].name);
        draw_series(&p->series[k], COL_SERIES + (c >= 0 ? c : (int)k % PLOT_MAX_SERIES));
    }
    /* Event ticks: series k's ticks fill row k of the strip above the x axis. */
    for (size_t m = 0; m < f->nmarks; m++) {
        const plot_mark *mk = &f->marks[m];
        if (!isfinite(mk->x) || mk->x < x0 || mk->x > x1)
            continue;
        int row = mk->series >= 0 && (size_t)mk->series < f->nlegend ? mk->series : 0;
        plcol0(mk->series >= 0 && (size_t)mk->series < f->nlegend ? COL_SERIES + mk->series : COL_GREY);
        plwidth(2.5);
        PLFLT x[2] = {mk->x, mk->x}, y[2] = {y0 + tick * (row + 0.15), y0 + tick * (row + 0.95)};
        plline(2, x, y);
        plwidth(1.0);
    }
    /* Each label once, above the strip, at the mean position of its ticks. */
    plcol0(COL_FG);
    plschr(0, 0.6);
    for (size_t m = 0; m < f->nmarks; m++) {
        const char *label = f->marks[m].label ? f->marks[m].label : "";
        int first = 1;
        for (size_t q = 0; q < m; q++)
            first &= strcmp(f->marks[q].label ? f->marks[q].label : "", label) != 0;
        if (!first)
            continue;
        double sum = 0;
        size_t n = 0;
        for (size_t q = m; q < f->nmarks; q++)
            if (!strcmp(f->marks[q].label ? f->marks[q].label : "", label) && isfinite(f->marks[q].x)) {
                sum += f->marks[q].x;
                n++;
            }
        if (n)
            plptex(sum / (double)n, y0 + tick * ((double)rows + 0.3), 1, 0, 0.5, label);
    }
    plschr(0, 1.0);
}

static void draw_legend(const plot_figure *f)
{
    pladv(0);
    plvpor(0.05, 0.95, 0.05, 0.95);
    plwind(0, 1, 0, 1);
    PLINT n = (PLINT)f->nlegend, opt[PLOT_MAX_SERIES], col[PLOT_MAX_SERIES], box[PLOT_MAX_SERIES], sty[PLOT_MAX_SERIES];
    PLFLT wid[PLOT_MAX_SERIES], scale[PLOT_MAX_SERIES];
    const char *text[PLOT_MAX_SERIES];
    PLINT zero_i[PLOT_MAX_SERIES] = {0}, pat[PLOT_MAX_SERIES] = {0};
    PLFLT zero_f[PLOT_MAX_SERIES] = {0}, box_w[PLOT_MAX_SERIES];
    const char *empty[PLOT_MAX_SERIES];
    for (PLINT k = 0; k < n; k++) {
        int banded = 0; /* a colour box only for a series drawn with a band */
        for (size_t p = 0; p < f->npanels; p++)
            for (size_t q = 0; q < f->panels[p].nseries; q++)
                banded |= f->panels[p].series[q].sd && f->legend[k] && f->panels[p].series[q].name &&
                          !strcmp(f->panels[p].series[q].name, f->legend[k]);
        opt[k] = PL_LEGEND_LINE | (banded ? PL_LEGEND_COLOR_BOX : 0);
        col[k] = COL_SERIES + k;
        box[k] = COL_SERIES + 100 + k;
        sty[k] = 1;
        wid[k] = 2.0;
        scale[k] = 1.0;
        box_w[k] = 0.0;
        text[k] = f->legend[k] ? f->legend[k] : "";
        empty[k] = "";
    }
    PLFLT lw, lh;
    plcol0(COL_FG);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND, PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_INSIDE, 0.02, 0.02, 0.15,
             COL_BG, COL_FG, 1, 0, 0, n, opt, 1.0, 1.2, 2.0, 1.0, col, text, box, pat, scale, box_w, col, sty, wid,
             zero_i, zero_f, zero_i, empty);
    if (f->legend_note) {
        /* Wrapped at words, about 30 characters a line. */
        plschr(0, 0.75);
        plcol0(COL_FG);
        char line[64];
        const char *p = f->legend_note;
        double y = 0.9 - lh - 0.08;
        while (*p) {
            size_t len = strlen(p), cut = len;
            if (len > 30) {
                cut = 30;
                while (cut > 0 && p[cut] != ' ')
                    cut--;
                if (cut == 0)
                    cut = len < 63 ? len : 63;
            }
            snprintf(line, sizeof line, "%.*s", (int)cut, p);
            plptex(0.03, y, 1, 0, 0, line);
            y -= 0.09;
            p += cut;
            while (*p == ' ')
                p++;
        }
        plschr(0, 1.0);
    }
}

int plot_figure_draw(const plot_figure *f, const char *path, plot_format fmt)
{
    if (!f || !path || f->npanels == 0 || f->npanels > PLOT_MAX_PANELS || f->nlegend > PLOT_MAX_SERIES ||
        f->nmarks > PLOT_MAX_MARKS)
        return PLOT_EARG;
    for (size_t p = 0; p < f->npanels; p++) {
        const plot_panel *pn = &f->panels[p];
        if (!pn->series || pn->nseries == 0 || pn->nseries > PLOT_MAX_SERIES)
            return PLOT_EARG;
        for (size_t k = 0; k < pn->nseries; k++)
            if (!pn->series[k].x || !pn->series[k].y)
                return PLOT_EARG;
        double x0, x1, y0, y1, t;
        if (range(pn, 0, &x0, &x1, &y0, &y1, &t) != 0)
            return PLOT_EARG;
    }
    size_t cells = f->npanels + 1, cols = cells <= 2 ? 2 : cells <= 4 ? 2 : 3, rows = (cells + cols - 1) / cols;
    char geometry[32];
    int w = fmt == PLOT_PNG ? 1800 : 1080, cell_h = fmt == PLOT_PNG ? 560 : 336;
    snprintf(geometry, sizeof geometry, "%dx%d", w, cell_h * (int)rows);

    const char *dev = fmt == PLOT_SVG ? "svg" : fmt == PLOT_PNG ? "pngcairo" : "pdfcairo";
    remove(path);
    /* PLplot ends the whole process when it cannot open its output file (plexit: "PLPLOT
     * ERROR, IMMEDIATE EXIT"), so whether the file can be written is found out here first. */
    FILE *probe = fopen(path, "wb");
    if (!probe || fclose(probe) != 0)
        return PLOT_EIO;
    plsdev(dev);
    plsfnam(path);
    plsetopt("geometry", geometry);
    plscmap0n(COL_SERIES + 100 + PLOT_MAX_SERIES);
    plscol0(COL_BG, 255, 255, 255);
    plscol0(COL_FG, 0, 0, 0);
    plscol0(COL_GREY, 120, 120, 120);
    for (int k = 0; k < PLOT_MAX_SERIES; k++) {
        plscol0(COL_SERIES + k, palette[k][0], palette[k][1], palette[k][2]);
        plscol0a(COL_SERIES + 100 + k, palette[k][0], palette[k][1], palette[k][2], 0.2);
    }
    plssub((PLINT)cols, (PLINT)rows);
    plinit();
    for (size_t p = 0; p < f->npanels; p++)
        draw_panel(f, &f->panels[p]);
    draw_legend(f);
    plend();

    struct stat sb;
    return stat(path, &sb) == 0 && sb.st_size > 0 ? PLOT_OK : PLOT_EIO;
}

/* plot_figure_copy's one block: a sizing pass with base NULL (nothing written, pointers NULL)
 * counts the bytes, a second pass with the block copies into it. */
typedef struct copy_arena {
    char *base;
    size_t used;
} copy_arena;

static void *arena_take(copy_arena *a, size_t n)
{
    size_t off = (a->used + 15) & ~(size_t)15;
    a->used = off + n;
    return a->base ? a->base + off : NULL;
}

static const char *arena_str(copy_arena *a, const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = arena_take(a, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static const double *arena_doubles(copy_arena *a, const double *v, size_t n)
{
    if (!v)
        return NULL;
    double *d = arena_take(a, n * sizeof *d);
    if (d && n)
        memcpy(d, v, n * sizeof *d);
    return d;
}

static plot_figure *copy_figure(copy_arena *a, const plot_figure *f)
{
    plot_figure *c = arena_take(a, sizeof *c);
    plot_panel *pn = f->panels ? arena_take(a, f->npanels * sizeof *pn) : NULL;
    const char **lg = f->legend ? arena_take(a, f->nlegend * sizeof *lg) : NULL;
    plot_mark *mk = f->marks ? arena_take(a, f->nmarks * sizeof *mk) : NULL;
    if (c) {
        *c = *f;
        c->panels = pn;
        c->legend = lg;
        c->marks = mk;
    }
    const char *xl = arena_str(a, f->xlabel), *note = arena_str(a, f->legend_note);
    if (c) {
        c->xlabel = xl;
        c->legend_note = note;
    }
    for (size_t p = 0; f->panels && p < f->npanels; p++) {
        const plot_panel *src = &f->panels[p];
        plot_series *se = src->series ? arena_take(a, src->nseries * sizeof *se) : NULL;
        const char *title = arena_str(a, src->title), *ylabel = arena_str(a, src->ylabel);
        if (pn)
            pn[p] = (plot_panel){title, ylabel, se, src->nseries};
        for (size_t k = 0; src->series && k < src->nseries; k++) {
            const plot_series *q = &src->series[k];
            const char *name = arena_str(a, q->name);
            const double *x = arena_doubles(a, q->x, q->n), *y = arena_doubles(a, q->y, q->n),
                         *sd = arena_doubles(a, q->sd, q->n);
            if (se)
                se[k] = (plot_series){name, x, y, sd, q->n};
        }
    }
    for (size_t k = 0; f->legend && k < f->nlegend; k++) {
        const char *name = arena_str(a, f->legend[k]);
        if (lg)
            lg[k] = name;
    }
    for (size_t m = 0; f->marks && m < f->nmarks; m++) {
        const char *label = arena_str(a, f->marks[m].label);
        if (mk)
            mk[m] = (plot_mark){label, f->marks[m].x, f->marks[m].series};
    }
    return c;
}

plot_figure *plot_figure_copy(const plot_figure *f)
{
    if (!f)
        return NULL;
    copy_arena a = {NULL, 0};
    copy_figure(&a, f);
    if (!(a.base = malloc(a.used)))
        return NULL;
    a.used = 0;
    return copy_figure(&a, f);
}

int plot_curves(const plot_spec *s, const char *path, plot_format fmt)
{
    if (!s || s->nseries == 0 || s->nseries > PLOT_MAX_SERIES || s->nmarks > PLOT_MAX_MARKS)
        return PLOT_EARG;
    const char *names[PLOT_MAX_SERIES];
    for (size_t k = 0; k < s->nseries; k++)
        names[k] = s->series[k].name;
    plot_panel panel = {s->title, s->ylabel, s->series, s->nseries};
    plot_figure f = {s->xlabel, &panel, 1, names, s->nseries, s->marks, s->nmarks, NULL};
    return plot_figure_draw(&f, path, fmt);
}
