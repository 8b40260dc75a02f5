/* test_filter.c - Butterworth design and zero-lag filtering (src/kin/filter.c, MODEL.md 6).
 *
 * Expected values come from the digital Butterworth magnitude formula after the bilinear
 * prewarp, |H1(f)| = 1 / sqrt(1 + (tan(pi f/fs) / tan(pi fd/fs))^(2N)), from the bilinear
 * images of the analog poles computed here, and from symmetry properties of a zero-phase
 * filter (impulse response symmetric, step response through one half at the step). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "kin_testutil.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/filter.h"

/* tan(pi fd / fs) of the single-pass design for the stated rule (filter.h). */
static double design_w(size_t order, double fc, double fs, kin_filter_cutoff_rule rule)
{
    double w = tan(M_PI * fc / fs);
    if (rule == KIN_FILTER_CUTOFF_ZERO_LAG)
        w /= pow(sqrt(2.0) - 1.0, 1.0 / (2.0 * (double)order));
    return w;
}

static double formula_gain(size_t order, double w, double f, double fs)
{
    double r = tan(M_PI * f / fs) / w;
    return 1.0 / sqrt(1.0 + pow(r, 2.0 * (double)order));
}

static kin_filter *make(size_t order, double fc, double fs, kin_filter_cutoff_rule rule)
{
    kin_filter *f = NULL;
    assert_int_equal(kin_filter_alloc(&f, order, fc, fs, rule), KIN_FILTER_OK);
    assert_non_null(f);
    return f;
}

static void test_strerror(void **state)
{
    (void)state;
    const char *unknown = kin_filter_strerror(-1);
    assert_non_null(unknown);
    assert_string_equal(unknown, kin_filter_strerror(KIN_FILTER_ECOUNT));
    for (int c = 0; c < KIN_FILTER_ECOUNT; c++) {
        const char *m = kin_filter_strerror(c);
        assert_non_null(m);
        assert_true(strcmp(m, unknown) != 0);
        for (int d = 0; d < c; d++)
            assert_true(strcmp(m, kin_filter_strerror(d)) != 0);
    }
}

static void test_alloc_errors(void **state)
{
    (void)state;
    kin_filter *f = (kin_filter *)&f; /* must be reset to NULL on failure */
    assert_int_equal(kin_filter_alloc(NULL, 2, 15, 200, KIN_FILTER_CUTOFF_ZERO_LAG), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_alloc(&f, 0, 15, 200, KIN_FILTER_CUTOFF_ZERO_LAG), KIN_FILTER_EORDER);
    assert_null(f);
    assert_int_equal(kin_filter_alloc(&f, KIN_FILTER_MAX_ORDER + 1, 15, 200, 0), KIN_FILTER_EORDER);
    assert_int_equal(kin_filter_alloc(&f, 2, 15, 0.0, 0), KIN_FILTER_ERATE);
    assert_int_equal(kin_filter_alloc(&f, 2, 15, NAN, 0), KIN_FILTER_ERATE);
    assert_int_equal(kin_filter_alloc(&f, 2, -1.0, 200, 0), KIN_FILTER_ECUTOFF);
    assert_int_equal(kin_filter_alloc(&f, 2, 100.0, 200, 0), KIN_FILTER_ECUTOFF);
    assert_int_equal(kin_filter_alloc(&f, 2, INFINITY, 200, 0), KIN_FILTER_ECUTOFF);
    assert_int_equal(kin_filter_alloc(&f, 2, NAN, 200, 0), KIN_FILTER_ECUTOFF);
    assert_int_equal(kin_filter_alloc(&f, 2, 15, 200, (kin_filter_cutoff_rule)7), KIN_FILTER_ERULE);
    assert_null(f);
    kin_filter_free(NULL);
}

static void test_accessor_errors(void **state)
{
    (void)state;
    kin_filter *f = make(3, 12.5, 240.0, KIN_FILTER_CUTOFF_ZERO_LAG);
    double b[3], a[3], g, x[4] = {1, 2, 3, 4};
    assert_int_equal(kin_filter_sections(f), 2);
    assert_int_equal(kin_filter_sections(NULL), 0);
    assert_int_equal(kin_filter_pad_length(NULL), 0);
    assert_int_equal(kin_filter_section(NULL, 0, b, a), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_section(f, 0, NULL, a), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_section(f, 0, b, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_section(f, 2, b, a), KIN_FILTER_ERANGE);
    assert_int_equal(kin_filter_section(f, 1, b, a), KIN_FILTER_OK);
    assert_true(b[2] == 0.0 && a[2] == 0.0); /* odd order: the last section is first order */
    assert_int_equal(kin_filter_gain(NULL, 1.0, &g), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_gain(f, 1.0, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_gain(f, -1.0, &g), KIN_FILTER_ERANGE);
    assert_int_equal(kin_filter_gain(f, 120.1, &g), KIN_FILTER_ERANGE);
    assert_int_equal(kin_filter_gain(f, NAN, &g), KIN_FILTER_ERANGE);
    assert_int_equal(kin_filter_run(NULL, x, NULL, 4, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run(f, NULL, NULL, 4, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run(f, x, NULL, 0, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run_xyz(f, NULL, NULL, 1, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run_xyz(f, x, NULL, SIZE_MAX / 2, NULL), KIN_FILTER_ENOMEM);
    kin_filter_free(f);
}

/* Section magnitudes against the prewarped digital Butterworth formula, orders 1-8, both
 * cutoff rules, at frequencies across the band; -3 dB at the cutoff per the rule. */
static void test_magnitude_formula(void **state)
{
    (void)state;
    const double fs = 200.0, fc = 15.0;
    const double freqs[] = {0.0, 1.7, 7.3, 15.0, 18.77, 33.3, 61.0, 99.9};
    for (size_t order = 1; order <= 8; order++) {
        for (int rule = 0; rule < 2; rule++) {
            kin_filter *f = make(order, fc, fs, (kin_filter_cutoff_rule)rule);
            double w = design_w(order, fc, fs, (kin_filter_cutoff_rule)rule);
            assert_int_equal(kin_filter_sections(f), (order + 1) / 2);
            for (size_t k = 0; k < sizeof freqs / sizeof freqs[0]; k++) {
                double g;
                assert_int_equal(kin_filter_gain(f, freqs[k], &g), KIN_FILTER_OK);
                KT_NEAR(g, formula_gain(order, w, freqs[k], fs), 1e-12);
            }
            double g;
            assert_int_equal(kin_filter_gain(f, fc, &g), KIN_FILTER_OK);
            if (rule == KIN_FILTER_CUTOFF_ZERO_LAG)
                KT_NEAR(g * g, 1.0 / sqrt(2.0), 1e-12); /* whole filter -3 dB */
            else
                KT_NEAR(g, 1.0 / sqrt(2.0), 1e-12); /* each pass -3 dB */
            kin_filter_free(f);
        }
    }
}

/* The section poles are the bilinear images z = (1 + w p) / (1 - w p) of the unit-circle
 * Butterworth poles p, and the pad length follows filter.h's formula from them. */
static void test_poles_and_pad(void **state)
{
    (void)state;
    const size_t orders[] = {1, 2, 3, 4, 7};
    for (size_t t = 0; t < sizeof orders / sizeof orders[0]; t++) {
        size_t n = orders[t];
        kin_filter *f = make(n, 9.5, 150.0, KIN_FILTER_CUTOFF_ZERO_LAG);
        double w = design_w(n, 9.5, 150.0, KIN_FILTER_CUTOFF_ZERO_LAG), rmax = 0.0;
        for (size_t k = 0; k < n; k++) {
            double complex p = cexp(I * M_PI * (double)(2 * k + n + 1) / (double)(2 * n));
            double complex z = (1.0 + w * p) / (1.0 - w * p);
            if (cabs(z) > rmax)
                rmax = cabs(z);
            /* z must be a root of one section's denominator. */
            double best = INFINITY;
            for (size_t s = 0; s < kin_filter_sections(f); s++) {
                double b[3], a[3];
                assert_int_equal(kin_filter_section(f, s, b, a), KIN_FILTER_OK);
                double r = cabs(z * z + a[1] * z + a[2]);
                if (a[2] == 0.0)
                    r = cabs(z + a[1]);
                if (r < best)
                    best = r;
            }
            assert_true(best < 1e-12);
        }
        double p = ceil(log(1e-4) / log(rmax));
        if (p < 3.0 * (double)n)
            p = 3.0 * (double)n;
        assert_int_equal(kin_filter_pad_length(f), (size_t)p);
        kin_filter_free(f);
    }
}

/* Least-squares amplitude and phase of y against sin(w i) over [i0, i1). */
static void sine_fit(const double *y, size_t i0, size_t i1, double om, double *amp, double *ph)
{
    double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
    for (size_t i = i0; i < i1; i++) {
        double s = sin(om * (double)i), c = cos(om * (double)i);
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y[i] * s;
        yc += y[i] * c;
    }
    double det = ss * cc - sc * sc;
    double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
    *amp = hypot(a, b);
    *ph = atan2(b, a);
}

/* A sinusoid well below the cutoff comes out with no lag and amplitude |H1|^2. */
static void test_zero_phase_sinusoid(void **state)
{
    (void)state;
    const double fs = 200.0, f0 = 4.3, amp = 0.0237;
    const size_t n = 2000;
    for (size_t order = 2; order <= 3; order++) {
        kin_filter *f = make(order, 15.0, fs, KIN_FILTER_CUTOFF_ZERO_LAG);
        double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
        assert_non_null(x);
        assert_non_null(y);
        double om = 2.0 * M_PI * f0 / fs;
        for (size_t i = 0; i < n; i++)
            x[i] = y[i] = amp * sin(om * (double)i);
        assert_int_equal(kin_filter_run(f, y, NULL, n, NULL), KIN_FILTER_OK);
        double g;
        assert_int_equal(kin_filter_gain(f, f0, &g), KIN_FILTER_OK);
        double a, ph;
        sine_fit(y, 200, n - 200, om, &a, &ph);
        KT_NEAR(a, amp * g * g, amp * 1e-9);
        assert_true(fabs(ph) < 1e-9);
        /* Cross-correlation with the input peaks at lag 0. */
        double best = -INFINITY;
        int best_lag = 99;
        for (int lag = -10; lag <= 10; lag++) {
            double r = 0;
            for (size_t i = 100; i < n - 100; i++)
                r += x[i] * y[(size_t)((long)i + lag)];
            if (r > best) {
                best = r;
                best_lag = lag;
            }
        }
        assert_int_equal(best_lag, 0);
        free(x);
        free(y);
        kin_filter_free(f);
    }
}

/* Impulse response: symmetric about the impulse (zero phase), sums to 1 (DC gain), and its
 * DTFT is the squared single-pass magnitude, i.e. the zero-lag response definition. */
static void test_impulse(void **state)
{
    (void)state;
    const double fs = 250.0;
    const size_t n = 1001, k0 = 500;
    kin_filter *f = make(2, 11.0, fs, KIN_FILTER_CUTOFF_ZERO_LAG);
    double *y = calloc(n, sizeof *y);
    assert_non_null(y);
    y[k0] = 1.0;
    assert_int_equal(kin_filter_run(f, y, NULL, n, NULL), KIN_FILTER_OK);
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        sum += y[i];
    KT_NEAR(sum, 1.0, 1e-12);
    for (size_t j = 1; j < 400; j++)
        KT_NEAR(y[k0 + j], y[k0 - j], 1e-15);
    const double fr[] = {0.0, 5.1, 11.0, 20.0, 47.0};
    for (size_t t = 0; t < sizeof fr / sizeof fr[0]; t++) {
        double complex h = 0.0;
        for (size_t i = 0; i < n; i++)
            h += y[i] * cexp(-I * 2.0 * M_PI * fr[t] / fs * ((double)i - (double)k0));
        double w = design_w(2, 11.0, fs, KIN_FILTER_CUTOFF_ZERO_LAG);
        double g = formula_gain(2, w, fr[t], fs);
        KT_NEAR(creal(h), g * g, 1e-12);
        assert_true(fabs(cimag(h)) < 1e-12);
    }
    free(y);
    kin_filter_free(f);
}

/* Step in the middle: constant parts are kept and the response passes through one half
 * between the two samples at the step (antisymmetry of a zero-phase step response). */
static void test_step_and_constant(void **state)
{
    (void)state;
    const size_t n = 800, k0 = 400;
    kin_filter *f = make(2, 15.0, 200.0, KIN_FILTER_CUTOFF_ZERO_LAG);
    double *y = malloc(n * sizeof *y);
    assert_non_null(y);
    for (size_t i = 0; i < n; i++)
        y[i] = i < k0 ? 1.25 : 3.75;
    assert_int_equal(kin_filter_run(f, y, NULL, n, NULL), KIN_FILTER_OK);
    KT_NEAR(y[k0 - 1] + y[k0], 1.25 + 3.75, 1e-12);
    for (size_t i = 0; i < 100; i++) {
        KT_NEAR(y[i], 1.25, 1e-12);
        KT_NEAR(y[n - 1 - i], 3.75, 1e-12);
    }
    free(y);
    kin_filter_free(f);
}

/* Odd reflection keeps the ends from ringing.  A ramp continues through an odd reflection
 * with no kink, so the only end error is the start-up of the constant initial state, which
 * the pad decays by 1e-4; a slow sinusoid has a curvature jump at the reflection point, and
 * its ends stay within 1% of the amplitude of the ideal filtered sinusoid. */
static void test_edges(void **state)
{
    (void)state;
    const double fs = 200.0;
    const size_t n = 300;
    kin_filter *f = make(2, 15.0, fs, KIN_FILTER_CUTOFF_ZERO_LAG);
    double *y = malloc(n * sizeof *y);
    assert_non_null(y);
    const double slope = 0.0173;
    for (size_t i = 0; i < n; i++)
        y[i] = 0.41 + slope * (double)i;
    assert_int_equal(kin_filter_run(f, y, NULL, n, NULL), KIN_FILTER_OK);
    for (size_t i = 0; i < n; i++)
        KT_NEAR(y[i], 0.41 + slope * (double)i, 1e-4 * slope * (double)kin_filter_pad_length(f));

    const double om = 2.0 * M_PI * 2.1 / fs, amp = 0.31, phase = 0.7;
    double g;
    assert_int_equal(kin_filter_gain(f, 2.1, &g), KIN_FILTER_OK);
    for (size_t i = 0; i < n; i++)
        y[i] = amp * sin(om * (double)i + phase);
    assert_int_equal(kin_filter_run(f, y, NULL, n, NULL), KIN_FILTER_OK);
    for (size_t i = 0; i < n; i++)
        KT_NEAR(y[i], g * g * amp * sin(om * (double)i + phase), 0.01 * amp);
    free(y);
    kin_filter_free(f);
}

/* Invalid samples split the signal; each run is filtered as if alone; a run shorter than
 * P + 1 is dropped and counted; invalid samples come back as NaN with mask 0. */
static void test_runs_and_mask(void **state)
{
    (void)state;
    kin_filter *f = make(2, 15.0, 200.0, KIN_FILTER_CUTOFF_ZERO_LAG);
    size_t p = kin_filter_pad_length(f);
    const size_t n = 400;
    double *x = malloc(n * sizeof *x), *ref = malloc(n * sizeof *ref);
    unsigned char *v = malloc(n);
    assert_non_null(x);
    assert_non_null(ref);
    assert_non_null(v);
    for (size_t i = 0; i < n; i++) {
        x[i] = ref[i] = cos(0.05 * (double)i) + 0.3 * sin(0.61 * (double)i);
        v[i] = 1;
    }
    /* runs: [0,150) valid; 150 NaN; [151,200) masked at 170 -> [151,170), [171,200);
     * 199 masked, [200, 200+p) then a masked sample: a run of p samples; rest valid. */
    x[150] = NAN;
    v[170] = 0;
    size_t short_end = 200 + p;
    v[199] = 0;
    v[short_end] = 0;
    kin_filter_stats st;
    assert_int_equal(kin_filter_run(f, x, v, n, &st), KIN_FILTER_OK);
    /* Run [200, short_end) has P samples and must be dropped; [151,170) and [171,199)
     * may be short as well, depending on P. */
    size_t expect_drop = 0, expect_frames = 0, expect_ok = 0;
    size_t rs[] = {0, 151, 171, 200, short_end + 1}, re[] = {150, 170, 199, short_end, n};
    for (size_t r = 0; r < 5; r++) {
        size_t len = re[r] - rs[r];
        if (len < p + 1) {
            expect_drop++;
            expect_frames += len;
            for (size_t i = rs[r]; i < re[r]; i++) {
                assert_true(isnan(x[i]));
                assert_int_equal(v[i], 0);
            }
        } else {
            expect_ok++;
            double *seg = malloc(len * sizeof *seg);
            assert_non_null(seg);
            memcpy(seg, ref + rs[r], len * sizeof *seg);
            assert_int_equal(kin_filter_run(f, seg, NULL, len, NULL), KIN_FILTER_OK);
            for (size_t i = 0; i < len; i++)
                assert_true(seg[i] == x[rs[r] + i]);
            free(seg);
        }
    }
    assert_true(expect_drop >= 1); /* [200-ish, short_end) has fewer than P + 1 samples */
    assert_int_equal(st.runs_dropped, expect_drop);
    assert_int_equal(st.frames_dropped, expect_frames);
    assert_int_equal(st.runs_filtered, expect_ok);
    assert_true(isnan(x[150]) && v[150] == 0);
    assert_true(isnan(x[170]) && v[170] == 0);
    free(x);
    free(ref);
    free(v);
    kin_filter_free(f);
}

/* Cutoff 0: the identity on valid samples, NaN elsewhere. */
static void test_off(void **state)
{
    (void)state;
    kin_filter *f = make(2, 0.0, 200.0, KIN_FILTER_CUTOFF_ZERO_LAG);
    assert_int_equal(kin_filter_sections(f), 0);
    assert_int_equal(kin_filter_pad_length(f), 0);
    double g;
    assert_int_equal(kin_filter_gain(f, 50.0, &g), KIN_FILTER_OK);
    assert_true(g == 1.0);
    double x[5] = {1.5, 2.5, 3.5, 4.5, 5.5};
    unsigned char v[5] = {1, 1, 0, 1, 1};
    kin_filter_stats st;
    assert_int_equal(kin_filter_run(f, x, v, 5, &st), KIN_FILTER_OK);
    assert_true(x[0] == 1.5 && x[1] == 2.5 && x[3] == 4.5 && x[4] == 5.5);
    assert_true(isnan(x[2]));
    assert_int_equal(st.runs_filtered + st.runs_dropped + st.frames_dropped, 0);
    kin_filter_free(f);
}

/* xyz: each coordinate as a single signal; a NaN coordinate invalidates the frame. */
static void test_xyz(void **state)
{
    (void)state;
    kin_filter *f = make(2, 15.0, 200.0, KIN_FILTER_CUTOFF_ZERO_LAG);
    const size_t n = 240;
    double *xyz = malloc(3 * n * sizeof *xyz), *c = malloc(n * sizeof *c);
    unsigned char *v = malloc(n);
    assert_non_null(xyz);
    assert_non_null(c);
    assert_non_null(v);
    for (size_t i = 0; i < n; i++) {
        for (size_t k = 0; k < 3; k++)
            xyz[3 * i + k] = sin(0.03 * (double)(i * (k + 1))) + 0.1 * (double)k;
        v[i] = 1;
    }
    xyz[3 * 120 + 1] = NAN;
    assert_int_equal(kin_filter_run_xyz(f, xyz, v, n, NULL), KIN_FILTER_OK);
    assert_int_equal(v[120], 0);
    for (size_t k = 0; k < 3; k++) {
        assert_true(isnan(xyz[3 * 120 + k]));
        for (size_t i = 0; i < 120; i++)
            c[i] = sin(0.03 * (double)(i * (k + 1))) + 0.1 * (double)k;
        assert_int_equal(kin_filter_run(f, c, NULL, 120, NULL), KIN_FILTER_OK);
        for (size_t i = 0; i < 120; i++)
            assert_true(c[i] == xyz[3 * i + k]);
    }
    free(xyz);
    free(c);
    free(v);
    kin_filter_free(f);
}

/* ---- the channels filtered side by side against the one-channel filter, bit for bit ---- */

static uint64_t lcg_state;
static double lcg_unif(void) /* in [0, 1) */
{
    lcg_state = lcg_state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(lcg_state >> 11) * 0x1.0p-53;
}

/* A random walk plus noise, n frames of xyz, with frames removed (whole, or one coordinate
 * NaN or infinite), values so large that the filtered ones overflow, runs of several lengths
 * (some shorter than the padding), and validity zeros; a seed per signal, so two signals made with the same gap seed share their gaps. */
static void random_xyz(double *xyz, unsigned char *v, size_t n, uint64_t value_seed, uint64_t gap_seed, int gaps)
{
    lcg_state = value_seed;
    double w[3] = {lcg_unif(), lcg_unif(), lcg_unif()};
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < 3; k++) {
            w[k] += 0.01 * (lcg_unif() - 0.5);
            xyz[3 * i + k] = w[k] + 0.002 * (lcg_unif() - 0.5);
        }
    for (size_t i = 0; i < n; i++)
        v[i] = 1;
    if (!gaps)
        return;
    lcg_state = gap_seed;
    for (size_t g = 0; g < 6; g++) {
        size_t at = (size_t)(lcg_unif() * (double)n), len = 1 + (size_t)(lcg_unif() * 12.0);
        int kind = (int)(lcg_unif() * 5.0);
        for (size_t i = at; i < at + len && i < n; i++) {
            if (kind == 0)
                v[i] = 0;
            else if (kind == 1)
                xyz[3 * i] = xyz[3 * i + 1] = xyz[3 * i + 2] = NAN;
            else if (kind == 2)
                xyz[3 * i + 1] = NAN;
            else if (kind == 3)
                xyz[3 * i + 2] = (i % 2) ? INFINITY : -INFINITY;
            else /* finite, but the filter overflows near it: the frames become invalid */
                xyz[3 * i] = (i % 2) ? 1.7e308 : -1.7e308;
        }
    }
}

/* kin_filter_run_xyz on one signal, checked against kin_filter_run on each coordinate with
 * the frame validity of kin_filter_run_xyz (valid and all three finite): the same bits,
 * validity and counts. */
static void check_xyz_vs_one_channel(kin_filter *f, const double *in, const unsigned char *vin, size_t n)
{
    double *x = malloc(3 * n * sizeof *x), *c = malloc(n * sizeof *c), *ref = malloc(3 * n * sizeof *ref);
    unsigned char *v = malloc(n), *vc = malloc(n), *vref = malloc(n);
    assert_true(x && c && ref && v && vc && vref);
    memcpy(x, in, 3 * n * sizeof *x);
    memcpy(v, vin, n);
    kin_filter_stats st, stc = {0, 0, 0};
    assert_int_equal(kin_filter_run_xyz(f, x, v, n, &st), KIN_FILTER_OK);
    for (size_t k = 0; k < 3; k++) {
        for (size_t i = 0; i < n; i++) {
            c[i] = in[3 * i + k];
            vc[i] = vin[i] && isfinite(in[3 * i]) && isfinite(in[3 * i + 1]) && isfinite(in[3 * i + 2]);
        }
        assert_int_equal(kin_filter_run(f, c, vc, n, &stc), KIN_FILTER_OK);
        for (size_t i = 0; i < n; i++) {
            ref[3 * i + k] = c[i];
            vref[i] = k ? vref[i] && vc[i] : vc[i];
        }
    }
    /* A frame is valid when all three coordinates are (one that overflowed makes it invalid). */
    for (size_t i = 0; i < n; i++)
        if (!vref[i])
            ref[3 * i] = ref[3 * i + 1] = ref[3 * i + 2] = NAN;
    assert_memory_equal(x, ref, 3 * n * sizeof *x);
    assert_memory_equal(v, vref, n);
    assert_int_equal(st.runs_filtered, stc.runs_filtered);
    assert_int_equal(st.runs_dropped, stc.runs_dropped);
    assert_int_equal(st.frames_dropped, stc.frames_dropped);
    free(x);
    free(c);
    free(ref);
    free(v);
    free(vc);
    free(vref);
}

static void test_lanes_bit_for_bit(void **state)
{
    (void)state;
    /* Orders 1-4 of one pass (a first-order section, one and two second-order ones), off,
     * a short and a long padding. */
    const size_t orders[] = {1, 2, 3, 4, 2};
    const double cutoffs[] = {15.0, 15.0, 10.0, 20.0, 0.0};
    const double rates[] = {250.0, 200.0, 500.0, 250.0, 250.0};
    const size_t ns[] = {1, 5, 37, 300, 1201};
    for (size_t t = 0; t < sizeof orders / sizeof orders[0]; t++) {
        kin_filter *f = make(orders[t], cutoffs[t], rates[t], KIN_FILTER_CUTOFF_ZERO_LAG);
        for (size_t q = 0; q < sizeof ns / sizeof ns[0]; q++) {
            const size_t n = ns[q], count = 7;
            double *in[7], *x[7], *ref[7];
            unsigned char *vin[7], *v[7], *vref[7];
            for (size_t g = 0; g < count; g++) {
                in[g] = malloc(3 * n * sizeof(double));
                x[g] = malloc(3 * n * sizeof(double));
                ref[g] = malloc(3 * n * sizeof(double));
                vin[g] = malloc(n);
                v[g] = malloc(n);
                vref[g] = malloc(n);
                assert_true(in[g] && x[g] && ref[g] && vin[g] && v[g] && vref[g]);
                /* Signals 0, 2, 3 and 5 share their gaps, 1 and 4 have gaps of their own, 6 none. */
                uint64_t gap_seed = (g == 0 || g == 2 || g == 3 || g == 5) ? 99 : 1000 + g;
                random_xyz(in[g], vin[g], n, 17 + 31 * g + 1000 * t + 7 * q, gap_seed, g != 6);
                check_xyz_vs_one_channel(f, in[g], vin[g], n);
            }
            /* Several at once (a NULL validity for one of them) against one at a time. */
            kin_filter_stats st[7], stref[7];
            unsigned char *vp[7];
            for (size_t g = 0; g < count; g++) {
                memcpy(x[g], in[g], 3 * n * sizeof(double));
                memcpy(ref[g], in[g], 3 * n * sizeof(double));
                memcpy(v[g], vin[g], n);
                memcpy(vref[g], vin[g], n);
                vp[g] = g == 6 ? NULL : v[g];
                assert_int_equal(kin_filter_run_xyz(f, ref[g], g == 6 ? NULL : vref[g], n, &stref[g]), KIN_FILTER_OK);
            }
            assert_int_equal(kin_filter_run_xyz_many(f, x, vp, count, n, st), KIN_FILTER_OK);
            for (size_t g = 0; g < count; g++) {
                assert_memory_equal(x[g], ref[g], 3 * n * sizeof(double));
                assert_memory_equal(v[g], vref[g], n);
                assert_int_equal(st[g].runs_filtered, stref[g].runs_filtered);
                assert_int_equal(st[g].runs_dropped, stref[g].runs_dropped);
                assert_int_equal(st[g].frames_dropped, stref[g].frames_dropped);
            }
            for (size_t g = 0; g < count; g++) {
                free(in[g]);
                free(x[g]);
                free(ref[g]);
                free(vin[g]);
                free(v[g]);
                free(vref[g]);
            }
        }
        kin_filter_free(f);
    }
    /* The argument checks. */
    kin_filter *f = make(2, 15.0, 250.0, KIN_FILTER_CUTOFF_ZERO_LAG);
    double a[6] = {0}, *xs[2] = {a, NULL};
    unsigned char *vs[2] = {NULL, NULL};
    assert_int_equal(kin_filter_run_xyz_many(NULL, xs, vs, 1, 2, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run_xyz_many(f, xs, vs, 0, 2, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run_xyz_many(f, xs, vs, 2, 2, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run_xyz_many(f, xs, vs, 1, 0, NULL), KIN_FILTER_EINVAL);
    assert_int_equal(kin_filter_run_xyz_many(f, xs, vs, KIN_FILTER_MANY_MAX + 1, 2, NULL), KIN_FILTER_EINVAL);
    kin_filter_free(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_alloc_errors),
        cmocka_unit_test(test_accessor_errors),
        cmocka_unit_test(test_magnitude_formula),
        cmocka_unit_test(test_poles_and_pad),
        cmocka_unit_test(test_zero_phase_sinusoid),
        cmocka_unit_test(test_impulse),
        cmocka_unit_test(test_step_and_constant),
        cmocka_unit_test(test_edges),
        cmocka_unit_test(test_runs_and_mask),
        cmocka_unit_test(test_off),
        cmocka_unit_test(test_xyz),
        cmocka_unit_test(test_lanes_bit_for_bit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
