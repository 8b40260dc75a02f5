/* test_ghjc.c - glenohumeral joint centre of src/kin/ghjc.c (MODEL.md 2): cluster frame,
 * functional fit on simulated range-of-motion trials (known centre, 1 mm marker noise),
 * offset fallback, placement and trunk-frame mean.  The module's source is included so that
 * its allocations can be made to fail one by one (the ENOMEM paths). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

/* Allocation failure injection: the countdown-th allocation (0-based) fails; -1 never. */
static long alloc_countdown = -1;
static int alloc_fails(void)
{
    if (alloc_countdown < 0)
        return 0;
    return alloc_countdown-- == 0;
}
static void *t_malloc(size_t n)
{
    return alloc_fails() ? NULL : malloc(n);
}
static gsl_matrix *t_matrix_alloc(size_t a, size_t b)
{
    return alloc_fails() ? NULL : gsl_matrix_alloc(a, b);
}
static gsl_vector *t_vector_alloc(size_t a)
{
    return alloc_fails() ? NULL : gsl_vector_alloc(a);
}
static gsl_multifit_nlinear_workspace *t_nlinear_alloc(const gsl_multifit_nlinear_type *T,
                                                       const gsl_multifit_nlinear_parameters *p,
                                                       size_t n, size_t np)
{
    return alloc_fails() ? NULL : gsl_multifit_nlinear_alloc(T, p, n, np);
}
#define malloc t_malloc
#define gsl_matrix_alloc t_matrix_alloc
#define gsl_vector_alloc t_vector_alloc
#define gsl_multifit_nlinear_alloc t_nlinear_alloc
#include "kin/ghjc.c"
#undef malloc
#undef gsl_matrix_alloc
#undef gsl_vector_alloc
#undef gsl_multifit_nlinear_alloc

static void axis_angle(const double a[3], double t, double R[9])
{
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double u[3] = {a[0] / n, a[1] / n, a[2] / n};
    double c = cos(t), s = sin(t), v = 1.0 - c;
    R[0] = c + v * u[0] * u[0];
    R[1] = v * u[0] * u[1] - s * u[2];
    R[2] = v * u[0] * u[2] + s * u[1];
    R[3] = v * u[1] * u[0] + s * u[2];
    R[4] = c + v * u[1] * u[1];
    R[5] = v * u[1] * u[2] - s * u[0];
    R[6] = v * u[2] * u[0] - s * u[1];
    R[7] = v * u[2] * u[1] + s * u[0];
    R[8] = c + v * u[2] * u[2];
}

static void mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            T[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
    memcpy(C, T, sizeof T);
}

static void put(const double o[3], const double R[9], const double l[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = o[r] + R[3 * r] * l[0] + R[3 * r + 1] * l[1] + R[3 * r + 2] * l[2];
}

static uint64_t rng_state;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return ((double)(rng_state >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
    return sqrt(-2.0 * log(urand())) * cos(2.0 * M_PI * urand());
}

/* A simulated range-of-motion trial: the scapula sways (translation and +/-8 deg), the
 * humerus swings about a centre fixed in the scapula by amplitude amp (rad) in two planes and
 * rotates about its axis; the EJC is the midpoint of two epicondyle markers.  Marker noise of
 * sd metres per coordinate on RSAA, RSAC, RSPC, RELB, REMP. */
struct rom {
    size_t n;
    double *rsaa, *rsac, *rspc, *ejc, *ghjc, *clean_a, *clean_c, *clean_p;
};

static void rom_free(struct rom *r)
{
    free(r->rsaa);
    free(r->rsac);
    free(r->rspc);
    free(r->ejc);
    free(r->ghjc);
    free(r->clean_a);
    free(r->clean_c);
    free(r->clean_p);
}

/* The GHJC in the scapula frame of the trials rom_make simulates (tests vary it). */
static double rom_centre[3] = {-0.0113, 0.0237, -0.0461};

static void rom_make(struct rom *r, size_t n, double amp, double sd, uint64_t seed)
{
    rng_state = seed;
    r->n = n;
    double **arr[] = {&r->rsaa, &r->rsac, &r->rspc, &r->ejc,
                      &r->ghjc, &r->clean_a, &r->clean_c, &r->clean_p};
    for (size_t k = 0; k < 8; k++) {
        *arr[k] = calloc(3 * n, sizeof(double));
        assert_non_null(*arr[k]);
    }
    const double la[3] = {0.058, 0.016, 0.008}, lc[3] = {0.0, 0.0, 0.0},
                 lp[3] = {-0.047, 0.052, -0.004};
    const double *g_s = rom_centre; /* GHJC in the scapula frame */
    const double ax1[3] = {1, 0, 0}, ax2[3] = {0, 1, 0}, ax3[3] = {0.1, -0.3, 1};
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / 250.0;
        double S[9], Sa[9], Sb[9], A1[9], A2[9], A3[9], H[9], HS[9];
        axis_angle(ax3, 0.14 * sin(1.3 * t), Sa);
        axis_angle(ax1, 0.09 * sin(0.7 * t + 0.4), Sb);
        mul(Sa, Sb, S);
        double o[3] = {0.52 + 0.03 * sin(0.9 * t), -0.31 + 0.02 * cos(1.1 * t), 1.43};
        double a[3], c[3], p[3], g[3];
        put(o, S, la, a);
        put(o, S, lc, c);
        put(o, S, lp, p);
        put(o, S, g_s, g);
        axis_angle(ax1, amp * sin(2.0 * M_PI * 0.61 * t), A1);
        axis_angle(ax2, amp * 0.8 * sin(2.0 * M_PI * 0.37 * t + 1.0), A2);
        axis_angle(ax3, 0.6 * sin(2.0 * M_PI * 0.23 * t), A3);
        mul(A1, A2, H);
        mul(H, A3, H);
        mul(S, H, HS);
        const double el[3] = {0.0, -0.036, -0.2913}, em[3] = {0.0, 0.036, -0.2913};
        double relb[3], remp[3];
        put(g, HS, el, relb);
        put(g, HS, em, remp);
        for (int k = 0; k < 3; k++) {
            r->clean_a[3 * i + k] = a[k];
            r->clean_c[3 * i + k] = c[k];
            r->clean_p[3 * i + k] = p[k];
            r->ghjc[3 * i + k] = g[k];
            r->rsaa[3 * i + k] = a[k] + sd * gauss();
            r->rsac[3 * i + k] = c[k] + sd * gauss();
            r->rspc[3 * i + k] = p[k] + sd * gauss();
            double nl = relb[k] + sd * gauss(), nm = remp[k] + sd * gauss();
            r->ejc[3 * i + k] = 0.5 * (nl + nm);
        }
    }
}

/* Largest distance over the trial between the fitted centre placed with the clean cluster
 * and the true GHJC. */
static double rom_error(const struct rom *r, const double centre[3])
{
    double worst = 0.0;
    for (size_t i = 0; i < r->n; i++) {
        kin_frames_frame cl;
        double g[3];
        assert_int_equal(kin_ghjc_cluster_frame(r->clean_a + 3 * i, r->clean_c + 3 * i,
                                                r->clean_p + 3 * i, NULL, &cl),
                         KIN_GHJC_OK);
        assert_int_equal(kin_ghjc_place(&cl, centre, g), KIN_GHJC_OK);
        double d = hypot(hypot(g[0] - r->ghjc[3 * i], g[1] - r->ghjc[3 * i + 1]),
                         g[2] - r->ghjc[3 * i + 2]);
        if (d > worst)
            worst = d;
    }
    return worst;
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < KIN_GHJC_NSTATUS; s++) {
        const char *m = kin_ghjc_strerror(s);
        assert_non_null(m);
        assert_true(strlen(m) > 5);
        assert_null(strstr(m, "unknown"));
    }
    assert_non_null(strstr(kin_ghjc_strerror(-1), "unknown"));
    assert_non_null(strstr(kin_ghjc_strerror(KIN_GHJC_NSTATUS), "unknown"));
}

/* Markers laid out so that the cluster axes are the lab axes, then turned by Q and moved:
 * the frame must be (c, Q). */
static void test_cluster_frame(void **state)
{
    (void)state;
    double Q[9], ax[3] = {-0.3, 0.5, 0.81};
    axis_angle(ax, 2.17, Q);
    const double c[3] = {0.71, -0.44, 1.52};
    const double la[3] = {0.043, 0, 0}, lp[3] = {-0.021, 0.033, 0}, l0[3] = {0, 0, 0};
    double a[3], p[3], cc[3];
    put(c, Q, la, a);
    put(c, Q, lp, p);
    put(c, Q, l0, cc);
    kin_frames_frame f;
    assert_int_equal(kin_ghjc_cluster_frame(a, cc, p, NULL, &f), KIN_GHJC_OK);
    for (int k = 0; k < 9; k++)
        assert_true(fabs(f.R[k] - Q[k]) < 1e-14);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(f.o[k] - c[k]) < 1e-15);
    /* Collinear and coincident markers, NaN, bad arguments. */
    const double lq[3] = {-0.03, 1e-6, 0};
    double q[3];
    put(c, Q, lq, q);
    assert_int_equal(kin_ghjc_cluster_frame(a, cc, q, NULL, &f), KIN_GHJC_EGEOM);
    assert_int_equal(kin_ghjc_cluster_frame(cc, cc, p, NULL, &f), KIN_GHJC_EGEOM);
    assert_int_equal(kin_ghjc_cluster_frame(a, cc, cc, NULL, &f), KIN_GHJC_EGEOM);
    double bad[3] = {0, 0, NAN};
    assert_int_equal(kin_ghjc_cluster_frame(a, bad, p, NULL, &f), KIN_GHJC_ENAN);
    assert_int_equal(kin_ghjc_cluster_frame(a, cc, p, NULL, NULL), KIN_GHJC_EARG);
    const kin_frames_tol bt[3] = {{0.0, 0.01}, {1e-4, 0.0}, {1e-4, 1.0}};
    for (int k = 0; k < 3; k++)
        assert_int_equal(kin_ghjc_cluster_frame(a, cc, p, &bt[k], &f), KIN_GHJC_EARG);
}

/* Without noise the centre is exact; with 1 mm noise on every marker (unfiltered) of an 8 s
 * trial swinging the arm +/-80 and +/-64 deg it is within 1 mm, for eight noise draws. */
static void test_functional(void **state)
{
    (void)state;
    struct rom r;
    kin_ghjc_fit fit;
    rom_make(&r, 500, 0.9, 0.0, 0x1234567ULL);
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                     KIN_GHJC_OK);
    assert_true(rom_error(&r, fit.centre) < 1e-9);
    assert_true(fabs(fit.radius - 0.2913) < 1e-9);
    assert_true(fit.rms < 1e-10);
    assert_true(fit.rcond > 0.05);
    assert_int_equal(fit.n_used, 500);
    assert_int_equal(fit.n_skipped, 0);
    rom_free(&r);

    for (uint64_t seed = 1; seed <= 8; seed++) {
        rom_make(&r, 2000, 1.4, 0.001, 0xabcdef12ULL * seed);
        /* A few frames lost to gaps and a collapsed cluster must only be skipped. */
        r.ejc[3 * 17] = NAN;
        r.rsaa[3 * 200 + 1] = NAN;
        memcpy(r.rspc + 3 * 333, r.rsac + 3 * 333, 3 * sizeof(double));
        assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                         KIN_GHJC_OK);
        assert_int_equal(fit.n_used, 1997);
        assert_int_equal(fit.n_skipped, 3);
        double err = rom_error(&r, fit.centre);
        assert_true(err < 1e-3);
        /* The noise of the EJC seen from a noisy cluster is a few millimetres. */
        assert_true(fit.rms > 5e-4 && fit.rms < 6e-3);
        assert_true(fit.se > 0.0 && fit.se < 1e-3);
        assert_true(fit.n_iter < 50);
        rom_free(&r);
    }
}

/* Noise-free trials of many geometries (centre in the scapula, swing amplitude, length)
 * leave zero residual at the algebraic start, where no solver step can lower the cost: that
 * is the exact answer, and every one must be accepted, with the known centre to 1e-9 m.  The
 * same geometries with 0.5 mm marker noise (unfiltered) must fit too, within 2 mm (the
 * O(noise^2) bias of ghjc.h grows as the swing narrows). */
static void test_functional_exact_many(void **state)
{
    (void)state;
    struct rom r;
    kin_ghjc_fit fit;
    const double keep[3] = {rom_centre[0], rom_centre[1], rom_centre[2]};
    rng_state = 0x5eed1234ULL;
    for (int g = 0; g < 40; g++) {
        double c[3] = {0.04 * (urand() - 0.5), 0.06 * (urand() - 0.5), -0.02 - 0.05 * urand()};
        double amp = 0.8 + 0.6 * urand();
        size_t n = 600 + (size_t)(900.0 * urand());
        uint64_t seed = 1000u + (uint64_t)g;
        memcpy(rom_centre, c, sizeof c);
        rom_make(&r, n, amp, 0.0, seed);
        assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                         KIN_GHJC_OK);
        assert_true(rom_error(&r, fit.centre) < 1e-9);
        assert_true(fabs(fit.radius - 0.2913) < 1e-9);
        assert_true(fit.rms < 1e-10);
        rom_free(&r);
        memcpy(rom_centre, c, sizeof c);
        rom_make(&r, n, amp, 0.0005, seed);
        assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                         KIN_GHJC_OK);
        assert_true(rom_error(&r, fit.centre) < 2e-3);
        rom_free(&r);
    }
    memcpy(rom_centre, keep, sizeof keep);
}

/* Points exactly on a sphere, every coordinate a binary fraction (3-4-5 triangles on a radius
 * of 5/16 m about a dyadic centre): the algebraic start is the answer to the last bit, so no
 * refinement step can lower the cost; the fit must report success with the exact centre. */
static void test_sphere_exact_start(void **state)
{
    (void)state;
    const double c[3] = {0.125, -0.25, 0.0625};
    const double d[][3] = {{5, 0, 0},  {-5, 0, 0}, {0, 5, 0},  {0, -5, 0}, {0, 0, 5},
                           {0, 0, -5}, {3, 4, 0},  {0, 3, 4},  {4, 0, 3},  {-3, 4, 0},
                           {0, -3, 4}, {4, 0, -3}, {-4, -3, 0}, {0, 4, -3}, {-3, 0, -4},
                           {3, -4, 0}, {0, -4, -3}, {-4, 0, 3}, {4, 3, 0},  {3, 0, 4}};
    enum { M = sizeof d / sizeof d[0] };
    double e[3 * M];
    for (size_t i = 0; i < M; i++)
        for (int k = 0; k < 3; k++)
            e[3 * i + k] = c[k] + d[i][k] / 16.0;
    const kin_ghjc_opts o = KIN_GHJC_OPTS_DEFAULT;
    kin_ghjc_fit fit;
    memset(&fit, 0, sizeof fit);
    assert_int_equal(sphere_fit(e, M, &o, &fit), KIN_GHJC_OK);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(fit.centre[k] - c[k]) < 1e-15);
    assert_true(fabs(fit.radius - 0.3125) < 1e-15);
    assert_true(fit.rms < 1e-15);
}

/* Zero tolerances (nothing short of an exact stop passes): the fit still ends at the
 * default's centre, not in ENOCONV.  And stationary(), which accepts the point a driver
 * stops at when the gradient is nil to rounding, holds at that centre and not 1 mm away. */
static void test_converged_past_tolerances(void **state)
{
    (void)state;
    struct rom r;
    kin_ghjc_fit fit, tight_fit;
    rom_make(&r, 800, 1.2, 0.001, 4242);
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit), KIN_GHJC_OK);
    kin_ghjc_opts tight = KIN_GHJC_OPTS_DEFAULT;
    tight.max_iter = 60;
    tight.xtol = tight.gtol = tight.ftol = 0.0;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &tight, &tight_fit), KIN_GHJC_OK);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(tight_fit.centre[k] - fit.centre[k]) < 1e-9);
    /* The EJC in the cluster frame, as kin_ghjc_functional builds it. */
    double *e = malloc(r.n * 3 * sizeof *e);
    assert_non_null(e);
    for (size_t i = 0; i < r.n; i++) {
        kin_frames_frame cl;
        assert_int_equal(kin_ghjc_cluster_frame(r.rsaa + 3 * i, r.rsac + 3 * i, r.rspc + 3 * i, NULL, &cl), 0);
        double d[3] = {r.ejc[3 * i] - cl.o[0], r.ejc[3 * i + 1] - cl.o[1], r.ejc[3 * i + 2] - cl.o[2]};
        for (int k = 0; k < 3; k++)
            e[3 * i + k] = cl.R[k] * d[0] + cl.R[3 + k] * d[1] + cl.R[6 + k] * d[2];
    }
    struct sphere_data data = {e, r.n};
    gsl_multifit_nlinear_fdf fdf = {0};
    fdf.f = sphere_f;
    fdf.df = sphere_df;
    fdf.n = r.n;
    fdf.p = 4;
    fdf.params = &data;
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, r.n, 4);
    assert_non_null(w);
    double x[4] = {fit.centre[0], fit.centre[1], fit.centre[2], fit.radius};
    gsl_vector_view xv = gsl_vector_view_array(x, 4);
    assert_int_equal(gsl_multifit_nlinear_init(&xv.vector, &fdf, w), GSL_SUCCESS);
    assert_true(stationary(w));
    x[1] += 0.001;
    assert_int_equal(gsl_multifit_nlinear_init(&xv.vector, &fdf, w), GSL_SUCCESS);
    assert_false(stationary(w));
    gsl_multifit_nlinear_free(w);
    free(e);
    rom_free(&r);
}

static void test_too_little_motion(void **state)
{
    (void)state;
    struct rom r;
    kin_ghjc_fit fit;
    /* Swings of +/-1 deg: well conditioned data do not exist, with or without noise. */
    rom_make(&r, 400, 0.0175, 0.0, 99);
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                     KIN_GHJC_EMOTION);
    assert_true(fit.rcond < 0.02);
    rom_free(&r);
    rom_make(&r, 400, 0.0175, 0.001, 98);
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                     KIN_GHJC_EMOTION);
    rom_free(&r);
    /* A static trial: every frame the same pose, no sphere at all. */
    rom_make(&r, 100, 0.0, 0.0, 97);
    for (size_t i = 1; i < r.n; i++) {
        memcpy(r.rsaa + 3 * i, r.rsaa, 3 * sizeof(double));
        memcpy(r.rsac + 3 * i, r.rsac, 3 * sizeof(double));
        memcpy(r.rspc + 3 * i, r.rspc, 3 * sizeof(double));
        memcpy(r.ejc + 3 * i, r.ejc, 3 * sizeof(double));
    }
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, NULL, &fit),
                     KIN_GHJC_EMOTION);
    rom_free(&r);
}

static void test_functional_errors(void **state)
{
    (void)state;
    struct rom r;
    kin_ghjc_fit fit;
    kin_ghjc_opts o = KIN_GHJC_OPTS_DEFAULT;
    rom_make(&r, 120, 0.9, 0.001, 5);
    /* Too few frames in all, and too few usable. */
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, 19, &o, &fit),
                     KIN_GHJC_EFEW);
    assert_int_equal(fit.n_used, 19);
    for (size_t i = 0; i < 110; i++)
        r.ejc[3 * i + 2] = NAN;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &o, &fit),
                     KIN_GHJC_EFEW);
    assert_int_equal(fit.n_skipped, 110);
    rom_free(&r);
    rom_make(&r, 500, 1.4, 0.001, 6);
    /* No convergence: one iteration and tests that nothing short of an exact stop passes. */
    kin_ghjc_opts tight = o;
    tight.max_iter = 1;
    tight.xtol = tight.gtol = tight.ftol = 0.0;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &tight, &fit),
                     KIN_GHJC_ENOCONV);
    assert_int_equal(fit.n_iter, 1);
    /* Options and pointers. */
    kin_ghjc_opts b = o;
    b.min_frames = 4;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &b, &fit),
                     KIN_GHJC_EARG);
    b = o;
    b.min_rcond = NAN;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &b, &fit),
                     KIN_GHJC_EARG);
    b = o;
    b.max_iter = 0;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &b, &fit),
                     KIN_GHJC_EARG);
    b = o;
    b.xtol = -1.0;
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &b, &fit),
                     KIN_GHJC_EARG);
    assert_int_equal(kin_ghjc_functional(NULL, r.rsac, r.rspc, r.ejc, r.n, &o, &fit),
                     KIN_GHJC_EARG);
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &o, NULL),
                     KIN_GHJC_EARG);
    /* A frame count whose arrays could not be addressed. */
    assert_int_equal(kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, SIZE_MAX / 8, &o, &fit),
                     KIN_GHJC_EARG);
    /* Every allocation made to fail in turn gives ENOMEM and leaks nothing (ASan build);
     * past the last allocation the fit succeeds. */
    long k = 0;
    int st;
    size_t n_nomem = 0;
    for (;; k++) {
        alloc_countdown = k;
        st = kin_ghjc_functional(r.rsaa, r.rsac, r.rspc, r.ejc, r.n, &o, &fit);
        if (st != KIN_GHJC_ENOMEM)
            break;
        n_nomem++;
    }
    alloc_countdown = -1;
    assert_int_equal(st, KIN_GHJC_OK);
    /* malloc, six in the algebraic fit, the workspace, the covariance matrix. */
    assert_int_equal(n_nomem, 9);
    rom_free(&r);
}

static void test_offset(void **state)
{
    (void)state;
    const double rsac[3] = {0.512, -0.233, 1.447}, ejc[3] = {0.498, -0.301, 1.162};
    double z[3] = {0.1, 0.05, 0.97}, g[3];
    double nz = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
    for (int k = 0; k < 3; k++)
        z[k] /= nz;
    double d = sqrt(0.014 * 0.014 + 0.068 * 0.068 + 0.285 * 0.285);
    assert_int_equal(kin_ghjc_offset(rsac, ejc, z, 0.17, g), KIN_GHJC_OK);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(g[k] - (rsac[k] - 0.17 * d * z[k])) < 1e-15);
    assert_int_equal(kin_ghjc_offset(rsac, ejc, z, 0.0, g), KIN_GHJC_EARG);
    assert_int_equal(kin_ghjc_offset(rsac, ejc, z, INFINITY, g), KIN_GHJC_EARG);
    const double zlong[3] = {0, 0, 1.01}, zn[3] = {0, NAN, 1};
    assert_int_equal(kin_ghjc_offset(rsac, ejc, zlong, 0.17, g), KIN_GHJC_EARG);
    assert_int_equal(kin_ghjc_offset(rsac, ejc, zn, 0.17, g), KIN_GHJC_ENAN);
    assert_int_equal(kin_ghjc_offset(NULL, ejc, z, 0.17, g), KIN_GHJC_EARG);
}

/* Trunk frames of random orientation carry the GHJC at p_T plus a perturbation that averages
 * to zero; NaN frames are skipped. */
static void test_trunk_mean_and_place(void **state)
{
    (void)state;
    enum { N = 41 };
    kin_frames_frame t[N];
    double g[3 * N];
    const double pt[3] = {-0.0123, -0.1874, 0.2291};
    rng_state = 777;
    for (int i = 0; i < N; i++) {
        double ax[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5};
        axis_angle(ax, 3.0 * urand(), t[i].R);
        for (int k = 0; k < 3; k++)
            t[i].o[k] = urand();
        double sgn = (i % 2) ? 1.0 : -1.0;
        double pi_[3] = {pt[0] + sgn * 0.004, pt[1] - sgn * 0.002, pt[2]};
        if (i == N - 1) /* odd count: the last frame is NaN and must not count */
            pi_[0] = NAN;
        put(t[i].o, t[i].R, pi_, g + 3 * i);
        double chk[3];
        if (i < N - 1) {
            assert_int_equal(kin_ghjc_place(&t[i], pi_, chk), KIN_GHJC_OK);
            for (int k = 0; k < 3; k++)
                assert_true(fabs(chk[k] - g[3 * i + k]) < 1e-15);
        }
    }
    double p[3];
    size_t used;
    assert_int_equal(kin_ghjc_trunk_mean(t, g, N, p, &used), KIN_GHJC_OK);
    assert_int_equal(used, N - 1);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(p[k] - pt[k]) < 1e-14);
    t[0].R[4] = NAN;
    assert_int_equal(kin_ghjc_trunk_mean(t, g, 1, p, &used), KIN_GHJC_EFEW);
    assert_int_equal(used, 0);
    assert_int_equal(kin_ghjc_trunk_mean(NULL, g, N, p, NULL), KIN_GHJC_EARG);
    double out[3];
    assert_int_equal(kin_ghjc_place(&t[0], pt, out), KIN_GHJC_ENAN);
    const double pn[3] = {NAN, 0, 0};
    assert_int_equal(kin_ghjc_place(&t[1], pn, out), KIN_GHJC_ENAN);
    assert_int_equal(kin_ghjc_place(NULL, pt, out), KIN_GHJC_EARG);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_cluster_frame),
        cmocka_unit_test(test_functional),
        cmocka_unit_test(test_functional_exact_many),
        cmocka_unit_test(test_sphere_exact_start),
        cmocka_unit_test(test_converged_past_tolerances),
        cmocka_unit_test(test_too_little_motion),
        cmocka_unit_test(test_functional_errors),
        cmocka_unit_test(test_offset),
        cmocka_unit_test(test_trunk_mean_and_place),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
