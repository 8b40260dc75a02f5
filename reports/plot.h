/* plot.h - figures of the report: group-mean curves with a +/- SD band over the pitch
 * cycle, drawn by PLplot (the well-kept C plotting library of Debian, libplplot-dev) to
 * SVG (inlined in report.html), PNG and PDF (for papers).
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

/* A vertical line at x labelled `label` (e.g. mean MER and BR of a pitch type). */
typedef struct plot_mark {
    const char *label;
    double x;
    int series;   /* colour of that series, or -1 for grey */
} plot_mark;

typedef struct plot_spec {
    const char *title, *xlabel, *ylabel;
    const plot_series *series;
    size_t nseries;
    const plot_mark *marks;
    size_t nmarks;
} plot_spec;

/* Draws the figure into path.  Returns a plot_status. */
int plot_curves(const plot_spec *spec, const char *path, plot_format fmt) __attribute__((warn_unused_result));

#endif
