/* test_plot.c - the report's figures: each format is written and is what it claims to be
 * (SVG markup, PNG and PDF signatures), gaps in a series do not stop the figure, every
 * bad request gets its status, and a copy (plot_figure_copy) draws the same files as the
 * figure it was made from after that figure's arrays and text are overwritten. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "plot.h"
#include "testutil.h"

static char dir[256];

static void build(double *x, double *y, double *sd, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        x[i] = (double)i;
        y[i] = 40.0 * sin(0.0628 * (double)i) + 2.385;
        sd[i] = 5.0 + 0.05 * (double)i;
    }
    y[37] = NAN; /* a missing point splits the curve */
}

static void test_formats(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_plot"), 0);
    double x[101], y[101], sd[101], y2[101];
    build(x, y, sd, 101);
    for (size_t i = 0; i < 101; i++)
        y2[i] = y[i] * 0.9;
    plot_series s[2] = {{"FF", x, y, sd, 101}, {"CB <i>", x, y2, NULL, 101}};
    plot_mark m[2] = {{"MER", 55.0, 0}, {"BR", 68.0, 1}};
    plot_spec spec = {"GH internal-rotation moment", "pitch cycle (%)", "moment (N m)", s, 2, m, 2};
    const char *names[3] = {"f.svg", "f.png", "f.pdf"};
    for (int f = 0; f < 3; f++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, names[f]);
        assert_int_equal(plot_curves(&spec, path, (plot_format)f), PLOT_OK);
        size_t len;
        char *data = tu_read_file(path, &len);
        assert_non_null(data);
        assert_true(len > 500);
        if (f == 0)
            assert_non_null(strstr(data, "<svg"));
        else if (f == 1)
            assert_memory_equal(data, "\x89PNG", 4);
        else
            assert_memory_equal(data, "%PDF", 4);
        free(data);
    }
    tu_rmtree(dir);
}

/* A figure of five panels with the legend in its own cell and event ticks of two series. */
static void test_panels(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_plot"), 0);
    double x[101], y[101], sd[101], y2[101];
    build(x, y, sd, 101);
    for (size_t i = 0; i < 101; i++)
        y2[i] = y[i] * 0.8 - 3.1;
    plot_series s[2] = {{"CB", x, y2, sd, 101}, {"FF", x, y, sd, 101}};
    plot_panel p[5];
    static const char *const titles[5] = {"Biceps", "Triceps", "Deltoid", "Pectoralis major on GH horizontal abduction, a long title", "Infraspinatus"};
    for (int k = 0; k < 5; k++)
        p[k] = (plot_panel){titles[k], "N m", s, 2};
    const char *legend[2] = {"FF", "CB"};
    plot_mark m[4] = {{"MER", 55.0, 0}, {"MER", 56.5, 1}, {"BR", 68.0, 0}, {"BR", 69.2, 1}};
    plot_figure f = {"pitch cycle (%)", p, 5, legend, 2, m, 4, "ticks: mean MER and BR of each type"};
    char path[512];
    snprintf(path, sizeof path, "%s/panels.svg", dir);
    assert_int_equal(plot_figure_draw(&f, path, PLOT_SVG), PLOT_OK);
    size_t len;
    char *svg = tu_read_file(path, &len);
    assert_non_null(svg);
    assert_true(len > 2000);
    free(svg);
    f.npanels = PLOT_MAX_PANELS + 1;
    assert_int_equal(plot_figure_draw(&f, path, PLOT_SVG), PLOT_EARG);
    f.npanels = 5;
    f.nlegend = PLOT_MAX_SERIES + 1;
    assert_int_equal(plot_figure_draw(&f, path, PLOT_SVG), PLOT_EARG);
    f.nlegend = 2;
    p[2].nseries = 0;
    assert_int_equal(plot_figure_draw(&f, path, PLOT_SVG), PLOT_EARG);
    tu_rmtree(dir);
}

static void test_errors(void **state)
{
    (void)state;
    double x[3] = {0, 1, 2}, y[3] = {NAN, NAN, NAN};
    plot_series s = {"all missing", x, y, NULL, 3};
    plot_spec spec = {"t", "x", "y", &s, 1, NULL, 0};
    assert_int_equal(plot_curves(&spec, "/tmp/pitchlab_plot_never.svg", PLOT_SVG), PLOT_EARG);
    spec.nseries = 0;
    assert_int_equal(plot_curves(&spec, "/tmp/pitchlab_plot_never.svg", PLOT_SVG), PLOT_EARG);
    spec.nseries = PLOT_MAX_SERIES + 1;
    assert_int_equal(plot_curves(&spec, "/tmp/pitchlab_plot_never.svg", PLOT_SVG), PLOT_EARG);
    assert_int_equal(plot_curves(NULL, "/tmp/x.svg", PLOT_SVG), PLOT_EARG);
    /* A file that cannot be created is an error returned (PLplot itself would end the process). */
    double yy[3] = {1, 2, 3};
    plot_series ok = {"line", x, yy, NULL, 3};
    plot_spec good = {"t", "x", "y", &ok, 1, NULL, 0};
    for (int f = 0; f < 3; f++)
        assert_int_equal(plot_curves(&good, "/nonexistent-pitchlab-dir/figure.svg", (plot_format)f), PLOT_EIO);
    for (int c = 0; c < PLOT_NSTATUS; c++)
        assert_string_not_equal(plot_strerror(c), "unknown plot status");
    assert_string_equal(plot_strerror(PLOT_NSTATUS), "unknown plot status");
}

/* The copy owns everything: the source's arrays and strings are overwritten before the copy
 * is drawn, and its SVG and PNG are byte for byte those of the source drawn before. */
static void test_copy(void **state)
{
    (void)state;
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_plot"), 0);
    double x[101], y[101], sd[101], y2[101];
    build(x, y, sd, 101);
    for (size_t i = 0; i < 101; i++)
        y2[i] = y[i] * 0.7 + 1.5;
    char n0[8] = "FF", n1[8] = "CB", t0[32] = "Shoulder", t1[32] = "Elbow", yl[16] = "N m", xl[32] = "pitch cycle (%)",
         mer[8] = "MER", note[40] = "ticks: mean MER of each type";
    plot_series s0[2] = {{n0, x, y, sd, 101}, {n1, x, y2, NULL, 101}}, s1[1] = {{n1, x, y2, sd, 101}};
    plot_panel p[2] = {{t0, yl, s0, 2}, {t1, yl, s1, 1}};
    const char *legend[2] = {n0, n1};
    plot_mark m[2] = {{mer, 55.0, 0}, {mer, 57.0, 1}};
    plot_figure f = {xl, p, 2, legend, 2, m, 2, note};
    char path[512];
    size_t len[2][2];
    char *data[2][2];
    for (int fmt = 0; fmt < 2; fmt++) {
        snprintf(path, sizeof path, "%s/src.%s", dir, fmt ? "png" : "svg");
        assert_int_equal(plot_figure_draw(&f, path, (plot_format)fmt), PLOT_OK);
        data[0][fmt] = tu_read_file(path, &len[0][fmt]);
        assert_non_null(data[0][fmt]);
    }
    plot_figure *c = plot_figure_copy(&f);
    assert_non_null(c);
    assert_ptr_not_equal(c->panels, p);
    assert_ptr_not_equal(c->panels[0].series[0].x, x);
    for (size_t i = 0; i < 101; i++)
        x[i] = y[i] = y2[i] = sd[i] = -1.0;
    memset(n0, 'x', sizeof n0 - 1);
    memset(t0, 'y', sizeof t0 - 1);
    memset(mer, 'z', sizeof mer - 1);
    memset(note, 'w', sizeof note - 1);
    p[1].nseries = 0;
    for (int fmt = 0; fmt < 2; fmt++) {
        snprintf(path, sizeof path, "%s/copy.%s", dir, fmt ? "png" : "svg");
        assert_int_equal(plot_figure_draw(c, path, (plot_format)fmt), PLOT_OK);
        data[1][fmt] = tu_read_file(path, &len[1][fmt]);
        assert_non_null(data[1][fmt]);
        assert_int_equal(len[0][fmt], len[1][fmt]);
        assert_memory_equal(data[0][fmt], data[1][fmt], len[0][fmt]);
        free(data[0][fmt]);
        free(data[1][fmt]);
    }
    free(c);
    assert_null(plot_figure_copy(NULL));
    tu_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_formats), cmocka_unit_test(test_panels),
                                       cmocka_unit_test(test_errors), cmocka_unit_test(test_copy)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
