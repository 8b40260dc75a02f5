/* plot.h - figures of the report: group-mean curves with a +/- SD band over the pitch
 * cycle, drawn by PLplot (the well-kept C plotting library of Debian, libplplot-dev) to
 * SVG (embedded in report.html as an image), PNG and PDF (for papers), as grids of panels.
 *
 * A leaf: plain arrays in, one file out; no SQLite.  PLplot keeps its own global state, so
 * figures are drawn one at a time (the report stage is single-threaded); nothing of this
 * module's own is global. */
#ifndef PITCHLAB_PLOT_H
#define PITCHLAB_PLOT_H
#include <stddef.h>

#define PLOT_MAX_SERIES 8
#define PLOT_MAX_MARKS 8

typedef enum plot_status {
    PLOT_OK = 0,
    PLOT_EARG,      /* no series, a NULL array, too many series/marks, or no finite point */
    PLOT_EDEVICE,   /* PLplot has no driver for the format (plplot-driver-cairo for PNG/PDF) */
    PLOT_EIO,       /* the file was not written */
    PLOT_NSTATUS
} plot_status;

const char *plot_strerror(int status);

typedef enum plot_format { PLOT_SVG = 0, PLOT_PNG, PLOT_PDF } plot_format;

/* One curve: n points (x[i], y[i]) with an optional band y +/- sd[i] (sd NULL: none).
 * Non-finite points are skipped (the line breaks there). */
typedef struct plot_series {
    const char *name;
    const double *x, *y, *sd;
    size_t n;
} plot_series;

/* An event of one series at x (e.g. the mean MER and BR of a pitch type): drawn as a short
 * tick on the x axis in the series' colour, the ticks of each series at their own height
 * so that close events of several series stay apart; each label is written once. */
typedef struct plot_mark {
    const char *label;
    double x;
    int series;   /* colour of that series (index into the figure's legend), or -1 for grey */
} plot_mark;

/* One panel of a figure: its title, y label and curves.  A curve's colour is the position
 * of its name in the figure's legend (plot_figure.legend), so one pitch type has one colour
 * in every panel. */
typedef struct plot_panel {
    const char *title, *ylabel;
    const plot_series *series;
    size_t nseries;
} plot_panel;

#define PLOT_MAX_PANELS 12

/* A figure: panels on a grid (2 or 3 columns, as many rows as needed) with one cell kept for
 * the legend, so no legend covers a curve.  Bands are the series' colours (Okabe-Ito) with
 * alpha 0.2. */
typedef struct plot_figure {
    const char *xlabel;
    const plot_panel *panels;
    size_t npanels;
    const char *const *legend;     /* nlegend series names, colour order */
    size_t nlegend;
    const plot_mark *marks;        /* drawn in every panel */
    size_t nmarks;
    const char *legend_note;       /* a line under the legend (what the ticks mean); NULL for none */
} plot_figure;

/* Draws the figure into path.  Returns a plot_status (PLOT_EARG for no panel, more than
 * PLOT_MAX_PANELS, a legend over PLOT_MAX_SERIES, a panel without a finite point). */
int plot_figure_draw(const plot_figure *fig, const char *path, plot_format fmt) __attribute__((warn_unused_result));

/* A deep copy of fig (its panels, series arrays, legend, marks and text) in one allocation,
 * which free() releases; NULL when out of memory.  For drawing a figure again after the
 * caller's arrays are gone. */
plot_figure *plot_figure_copy(const plot_figure *fig);

typedef struct plot_spec {
    const char *title, *xlabel, *ylabel;
    const plot_series *series;
    size_t nseries;
    const plot_mark *marks;
    size_t nmarks;
} plot_spec;

/* One panel: the figure of plot_figure_draw with the series as its legend. */
int plot_curves(const plot_spec *spec, const char *path, plot_format fmt) __attribute__((warn_unused_result));

#endif
