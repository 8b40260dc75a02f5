/* plot.c - see plot.h.  Axes, ticks, labels and the legend are PLplot's; this file only
 * chooses ranges and colours and turns the series into lines and filled bands. */
#include "plot.h"

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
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

static int range(const plot_spec *s, double *x0, double *x1, double *y0, double *y1)
{
    *x0 = *y0 = INFINITY;
    *x1 = *y1 = -INFINITY;
    for (size_t k = 0; k < s->nseries; k++) {
        const plot_series *p = &s->series[k];
        for (size_t i = 0; i < p->n; i++) {
            double sd = p->sd && isfinite(p->sd[i]) ? p->sd[i] : 0;
            if (!isfinite(p->x[i]) || !isfinite(p->y[i]))
                continue;
            *x0 = fmin(*x0, p->x[i]);
            *x1 = fmax(*x1, p->x[i]);
            *y0 = fmin(*y0, p->y[i] - sd);
            *y1 = fmax(*y1, p->y[i] + sd);
        }
    }
    if (!isfinite(*x0) || !isfinite(*y0))
        return -1;
    if (*x1 <= *x0)
        *x1 = *x0 + 1;
    double pad = (*y1 - *y0) * 0.05;
    if (pad <= 0)
        pad = fabs(*y0) > 0 ? fabs(*y0) * 0.1 : 1;
    *y0 -= pad;
    *y1 += pad;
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

int plot_curves(const plot_spec *s, const char *path, plot_format fmt)
{
    if (!s || !path || s->nseries == 0 || s->nseries > PLOT_MAX_SERIES || s->nmarks > PLOT_MAX_MARKS)
        return PLOT_EARG;
    for (size_t k = 0; k < s->nseries; k++)
        if (!s->series[k].x || !s->series[k].y)
            return PLOT_EARG;
    double x0, x1, y0, y1;
    if (range(s, &x0, &x1, &y0, &y1) != 0)
        return PLOT_EARG;

    const char *dev = fmt == PLOT_SVG ? "svg" : fmt == PLOT_PNG ? "pngcairo" : "pdfcairo";
    remove(path);
    plsdev(dev);
    plsfnam(path);
    plsetopt("geometry", fmt == PLOT_PNG ? "1200x800" : "800x533");
    plscol0(COL_BG, 255, 255, 255);
    plscol0(COL_FG, 0, 0, 0);
    plscol0(COL_GREY, 120, 120, 120);
    plscmap0n(COL_SERIES + 100 + PLOT_MAX_SERIES);
    plscol0(COL_BG, 255, 255, 255);
    plscol0(COL_FG, 0, 0, 0);
    plscol0(COL_GREY, 120, 120, 120);
    for (int k = 0; k < PLOT_MAX_SERIES; k++) {
        plscol0(COL_SERIES + k, palette[k][0], palette[k][1], palette[k][2]);
        plscol0a(COL_SERIES + 100 + k, palette[k][0], palette[k][1], palette[k][2], 0.2);
    }
    plinit();
    plcol0(COL_FG);
    plenv(x0, x1, y0, y1, 0, 0);
    pllab(s->xlabel ? s->xlabel : "", s->ylabel ? s->ylabel : "", s->title ? s->title : "");
    for (size_t k = 0; k < s->nseries; k++)
        draw_series(&s->series[k], COL_SERIES + (int)k);
    for (size_t m = 0; m < s->nmarks; m++) {
        const plot_mark *mk = &s->marks[m];
        if (!isfinite(mk->x))
            continue;
        plcol0(mk->series >= 0 && (size_t)mk->series < s->nseries ? COL_SERIES + mk->series : COL_GREY);
        pllsty(2);
        PLFLT x[2] = {mk->x, mk->x}, y[2] = {y0, y1};
        plline(2, x, y);
        pllsty(1);
        /* Written up along its own line, ending near the top, so labels of close events do
         * not overlap each other. */
        plschr(0, 0.7);
        plptex(mk->x - (x1 - x0) * 0.004, y1 - (y1 - y0) * 0.02, 0, 1, 1.0, mk->label ? mk->label : "");
        plschr(0, 1.0);
    }

    /* Legend: one line entry per series. */
    PLINT n = (PLINT)s->nseries, opt[PLOT_MAX_SERIES], col[PLOT_MAX_SERIES], sty[PLOT_MAX_SERIES];
    PLFLT wid[PLOT_MAX_SERIES];
    const char *text[PLOT_MAX_SERIES];
    PLINT zero_i[PLOT_MAX_SERIES] = {0};
    PLFLT zero_f[PLOT_MAX_SERIES] = {0};
    const char *empty[PLOT_MAX_SERIES];
    for (PLINT k = 0; k < n; k++) {
        opt[k] = PL_LEGEND_LINE;
        col[k] = COL_SERIES + k;
        sty[k] = 1;
        wid[k] = 2.0;
        text[k] = s->series[k].name ? s->series[k].name : "";
        empty[k] = "";
    }
    PLFLT lw, lh;
    plcol0(COL_FG);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_BOTTOM | PL_POSITION_LEFT | PL_POSITION_INSIDE,
             0.02, 0.02, 0.1, COL_BG, COL_FG, 1, 0, 0, n, opt, 1.0, 1.0, 2.0, 1.0, col, text, zero_i, zero_i,
             zero_f, zero_f, col, sty, wid, zero_i, zero_f, zero_i, empty);
    plend();

    struct stat sb;
    return stat(path, &sb) == 0 && sb.st_size > 0 ? PLOT_OK : PLOT_EIO;
}
