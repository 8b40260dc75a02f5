/* filter.c - Butterworth low-pass design (analog poles, prewarping, bilinear transform) and
 * zero-lag forward-backward filtering with odd reflection padding, one valid run at a time.
 * Implements MODEL.md section 6; the rules (order, cutoff, padding, short runs) are stated
 * in filter.h. */
#include "kin/filter.h"

#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The padding ends where the slowest pole has decayed to this fraction of its start. */
#define KIN_FILTER_PAD_DECAY 1e-4

struct kin_filter {
    size_t order;
    size_t nsec;
    double rate_hz;
    double b[KIN_FILTER_MAX_ORDER][3];
    double a[KIN_FILTER_MAX_ORDER][3];
    size_t pad;
    double *work;     /* padded copy of one run; grown on demand */
    size_t work_cap;  /* doubles in work */
    unsigned char *mask; /* the valid frames of the signals filtered together; grown on demand */
    size_t mask_cap;
};

static const char *const kin_filt_messages[KIN_FILTER_ECOUNT] = {
    [KIN_FILTER_OK] = "success",
    [KIN_FILTER_EINVAL] = "invalid argument (NULL pointer or empty signal)",
    [KIN_FILTER_EORDER] = "filter order outside 1..KIN_FILT_MAX_ORDER",
    [KIN_FILTER_ECUTOFF] = "cutoff frequency negative, not finite or not below the Nyquist frequency",
    [KIN_FILTER_ERATE] = "sampling rate not positive and finite",
    [KIN_FILTER_ERULE] = "unknown cutoff rule",
    [KIN_FILTER_ERANGE] = "section index or frequency out of range",
    [KIN_FILTER_ENOMEM] = "out of memory or size overflow",
};

const char *kin_filter_strerror(int status)
{
    if (status < 0 || status >= KIN_FILTER_ECOUNT || !kin_filt_messages[status])
        return "unknown filter status";
    return kin_filt_messages[status];
}

/* Largest modulus of the roots of z^2 + a1 z + a2 (or z + a1 when first order). */
static double kin_filter_pole_radius(const double a[3], int second_order)
{
    if (!second_order)
        return fabs(a[1]);
    double disc = a[1] * a[1] - 4.0 * a[2];
    if (disc < 0.0)
        return sqrt(a[2]);
    double sq = sqrt(disc);
    double r1 = fabs((-a[1] + sq) / 2.0), r2 = fabs((-a[1] - sq) / 2.0);
    return r1 > r2 ? r1 : r2;
}

int kin_filter_alloc(kin_filter **out, size_t order, double cutoff_hz, double rate_hz,
                   kin_filter_cutoff_rule rule)
{
    if (!out)
        return KIN_FILTER_EINVAL;
    *out = NULL;
    if (order < 1 || order > KIN_FILTER_MAX_ORDER)
        return KIN_FILTER_EORDER;
    if (!isfinite(rate_hz) || rate_hz <= 0.0)
        return KIN_FILTER_ERATE;
    if (!isfinite(cutoff_hz) || cutoff_hz < 0.0 || cutoff_hz >= rate_hz / 2.0)
        return KIN_FILTER_ECUTOFF;
    if (rule != KIN_FILTER_CUTOFF_ZERO_LAG && rule != KIN_FILTER_CUTOFF_PER_PASS)
        return KIN_FILTER_ERULE;

    kin_filter *f = calloc(1, sizeof *f);
    if (!f)
        return KIN_FILTER_ENOMEM;
    f->order = order;
    f->rate_hz = rate_hz;
    if (cutoff_hz == 0.0) {
        *out = f;
        return KIN_FILTER_OK;
    }

    /* w = Omega_c / (2 fs): the prewarped analog cutoff in the bilinear transform's units. */
    double w = tan(M_PI * cutoff_hz / rate_hz);
    if (rule == KIN_FILTER_CUTOFF_ZERO_LAG)
        w /= pow(sqrt(2.0) - 1.0, 1.0 / (2.0 * (double)order));

    size_t npair = order / 2;
    double rmax = 0.0;
    for (size_t k = 0; k < npair; k++) {
        /* Left-half-plane pole angle of the pair k and N-1-k (conjugates). */
        double theta = M_PI * (double)(2 * k + order + 1) / (double)(2 * order);
        double c = cos(theta);
        double a0 = 1.0 - 2.0 * c * w + w * w;
        f->b[k][0] = w * w / a0;
        f->b[k][1] = 2.0 * w * w / a0;
        f->b[k][2] = w * w / a0;
        f->a[k][0] = 1.0;
        f->a[k][1] = 2.0 * (w * w - 1.0) / a0;
        f->a[k][2] = (1.0 + 2.0 * c * w + w * w) / a0;
        double r = kin_filter_pole_radius(f->a[k], 1);
        if (r > rmax)
            rmax = r;
    }
    f->nsec = npair;
    if (order % 2) {
        size_t k = f->nsec++;
        double a0 = 1.0 + w;
        f->b[k][0] = w / a0;
        f->b[k][1] = w / a0;
        f->b[k][2] = 0.0;
        f->a[k][0] = 1.0;
        f->a[k][1] = (w - 1.0) / a0;
        f->a[k][2] = 0.0;
        double r = kin_filter_pole_radius(f->a[k], 0);
        if (r > rmax)
            rmax = r;
    }

    /* Poles of a stable design lie strictly inside the unit circle; rmax can be ~0 for a
     * cutoff near Nyquist, where any short padding suffices. */
    size_t pad = 3 * order;
    if (rmax > 1e-12) {
        double p = ceil(log(KIN_FILTER_PAD_DECAY) / log(rmax));
        if (p > (double)pad)
            pad = (size_t)p;
    }
    f->pad = pad;
    *out = f;
    return KIN_FILTER_OK;
}

void kin_filter_free(kin_filter *f)
{
    if (!f)
        return;
    free(f->work);
    free(f->mask);
    free(f);
}

size_t kin_filter_sections(const kin_filter *f)
{
    return f ? f->nsec : 0;
}

int kin_filter_section(const kin_filter *f, size_t i, double b[3], double a[3])
{
    if (!f || !b || !a)
        return KIN_FILTER_EINVAL;
    if (i >= f->nsec)
        return KIN_FILTER_ERANGE;
    memcpy(b, f->b[i], sizeof f->b[i]);
    memcpy(a, f->a[i], sizeof f->a[i]);
    return KIN_FILTER_OK;
}

int kin_filter_gain(const kin_filter *f, double f_hz, double *gain)
{
    if (!f || !gain)
        return KIN_FILTER_EINVAL;
    if (!isfinite(f_hz) || f_hz < 0.0 || f_hz > f->rate_hz / 2.0)
        return KIN_FILTER_ERANGE;
    double complex z1 = cexp(-I * 2.0 * M_PI * f_hz / f->rate_hz); /* z^-1 */
    double complex h = 1.0;
    for (size_t k = 0; k < f->nsec; k++) {
        const double *b = f->b[k], *a = f->a[k];
        h *= (b[0] + b[1] * z1 + b[2] * z1 * z1) / (a[0] + a[1] * z1 + a[2] * z1 * z1);
    }
    *gain = cabs(h);
    return KIN_FILTER_OK;
}

size_t kin_filter_pad_length(const kin_filter *f)
{
    return f && f->nsec ? f->pad : 0;
}

/* One section over buf[0..m-1] in place (transposed direct form II), forward when dir > 0,
 * else backward, starting from the steady state of the first sample met: for a unit-DC-gain
 * section fed a constant c, s1 = (1 - b0) c and s2 = (b2 - a2) c. */
static void kin_filter_section_pass(const double b[3], const double a[3], double *buf, size_t m,
                                  int dir)
{
    double c = dir > 0 ? buf[0] : buf[m - 1];
    double s1 = (1.0 - b[0]) * c, s2 = (b[2] - a[2]) * c;
    for (size_t j = 0; j < m; j++) {
        size_t i = dir > 0 ? j : m - 1 - j;
        double x = buf[i];
        double y = b[0] * x + s1;
        s1 = b[1] * x - a[1] * y + s2;
        s2 = b[2] * x - a[2] * y;
        buf[i] = y;
    }
}

static int kin_filter_frame_valid(const double *x, size_t stride, size_t ncomp,
                                const unsigned char *valid, size_t i)
{
    if (valid && !valid[i])
        return 0;
    for (size_t c = 0; c < ncomp; c++)
        if (!isfinite(x[i * stride + c]))
            return 0;
    return 1;
}

/* Grows the work buffer to m doubles. */
static int kin_filter_reserve(kin_filter *f, size_t m)
{
    if (m <= f->work_cap)
        return KIN_FILTER_OK;
    if (m > SIZE_MAX / sizeof(double))
        return KIN_FILTER_ENOMEM;
    double *w = realloc(f->work, m * sizeof(double));
    if (!w)
        return KIN_FILTER_ENOMEM;
    f->work = w;
    f->work_cap = m;
    return KIN_FILTER_OK;
}

/* Filters component c of the run [s, s+len) of a strided signal. */
static void kin_filter_one_run(kin_filter *f, double *x, size_t stride, size_t c, size_t s,
                             size_t len)
{
    size_t p = f->pad, m = len + 2 * p;
    double *buf = f->work;
    const double x0 = x[s * stride + c], xe = x[(s + len - 1) * stride + c];
    for (size_t i = 0; i < len; i++)
        buf[p + i] = x[(s + i) * stride + c];
    for (size_t k = 1; k <= p; k++) {
        buf[p - k] = 2.0 * x0 - x[(s + k) * stride + c];
        buf[p + len - 1 + k] = 2.0 * xe - x[(s + len - 1 - k) * stride + c];
    }
    for (size_t k = 0; k < f->nsec; k++)
        kin_filter_section_pass(f->b[k], f->a[k], buf, m, +1);
    for (size_t k = 0; k < f->nsec; k++)
        kin_filter_section_pass(f->b[k], f->a[k], buf, m, -1);
    for (size_t i = 0; i < len; i++)
        x[(s + i) * stride + c] = buf[p + i];
}

/* ---- several channels at once ---------------------------------------------------------------
 * The recursion of one section is a chain of dependent multiplies and adds, so one channel
 * keeps the processor waiting on each sample.  Channels that share their runs (the x, y and
 * z of a marker; several markers with the same valid frames) are filtered side by side
 * instead: the padded runs are interleaved, lane l of row i being channel l's sample i, and
 * one loop advances every lane's section by one sample.  Each lane does exactly the
 * operations of kin_filter_section_pass on its own values, in the same order (the compiler
 * may pack lanes into vector registers, which changes no result: each lane's arithmetic is
 * the same IEEE operations, and C11 without FP_CONTRACT does not fuse them), so the output
 * is bit for bit that of kin_filter_one_run per channel. */

#define KIN_FILTER_LANES 6 /* lanes filtered together at most: 2 markers' xyz, state in 6 vector registers */

/* One section over the lanes [o, o + 6) of an interleaved buffer of w lanes and m rows,
 * forward when dir > 0, else backward, as three pairs in vector registers (GCC's vector
 * extension: each element's arithmetic is the scalar operation on that element, so the same
 * bits as one lane at a time). */
typedef double kin_filter_v2 __attribute__((vector_size(16)));

static void kin_filter_lanes_pass6(const double b[3], const double a[3], double *buf, size_t m, size_t w, size_t o,
                                   int dir)
{
    const double b0 = b[0], b1 = b[1], b2 = b[2], a1 = a[1], a2 = a[2];
    kin_filter_v2 s1[3], s2[3];
    const double *first = buf + (dir > 0 ? 0 : (m - 1) * w) + o;
    for (int l = 0; l < 3; l++) {
        kin_filter_v2 c;
        memcpy(&c, first + 2 * l, sizeof c);
        s1[l] = (1.0 - b0) * c;
        s2[l] = (b2 - a2) * c;
    }
    kin_filter_v2 p1 = s1[0], p2 = s1[1], p3 = s1[2], q1 = s2[0], q2 = s2[1], q3 = s2[2];
    for (size_t j = 0; j < m; j++) {
        double *row = buf + (dir > 0 ? j : m - 1 - j) * w + o;
        kin_filter_v2 x1, x2, x3;
        memcpy(&x1, row, sizeof x1);
        memcpy(&x2, row + 2, sizeof x2);
        memcpy(&x3, row + 4, sizeof x3);
        kin_filter_v2 y1 = b0 * x1 + p1, y2 = b0 * x2 + p2, y3 = b0 * x3 + p3;
        p1 = b1 * x1 - a1 * y1 + q1;
        p2 = b1 * x2 - a1 * y2 + q2;
        p3 = b1 * x3 - a1 * y3 + q3;
        q1 = b2 * x1 - a2 * y1;
        q2 = b2 * x2 - a2 * y2;
        q3 = b2 * x3 - a2 * y3;
        memcpy(row, &y1, sizeof y1);
        memcpy(row + 2, &y2, sizeof y2);
        memcpy(row + 4, &y3, sizeof y3);
    }
}

/* Three lanes (one marker's xyz) as a pair and a single. */
static void kin_filter_lanes_pass3(const double b[3], const double a[3], double *buf, size_t m, size_t w, size_t o,
                                   int dir)
{
    const double b0 = b[0], b1 = b[1], b2 = b[2], a1 = a[1], a2 = a[2];
    const double *first = buf + (dir > 0 ? 0 : (m - 1) * w) + o;
    kin_filter_v2 c;
    memcpy(&c, first, sizeof c);
    kin_filter_v2 p1 = (1.0 - b0) * c, q1 = (b2 - a2) * c;
    double p3 = (1.0 - b0) * first[2], q3 = (b2 - a2) * first[2];
    for (size_t j = 0; j < m; j++) {
        double *row = buf + (dir > 0 ? j : m - 1 - j) * w + o;
        kin_filter_v2 x1;
        memcpy(&x1, row, sizeof x1);
        double x3 = row[2];
        kin_filter_v2 y1 = b0 * x1 + p1;
        double y3 = b0 * x3 + p3;
        p1 = b1 * x1 - a1 * y1 + q1;
        p3 = b1 * x3 - a1 * y3 + q3;
        q1 = b2 * x1 - a2 * y1;
        q3 = b2 * x3 - a2 * y3;
        memcpy(row, &y1, sizeof y1);
        row[2] = y3;
    }
}

/* One lane (a lane left over; every caller filters whole xyz signals). */
static void kin_filter_lanes_pass1(const double b[3], const double a[3], double *buf, size_t m, size_t w, size_t o,
                                   int dir)
{
    const double b0 = b[0], b1 = b[1], b2 = b[2], a1 = a[1], a2 = a[2];
    const double c = buf[(dir > 0 ? 0 : (m - 1) * w) + o];
    double s1 = (1.0 - b0) * c, s2 = (b2 - a2) * c;
    for (size_t j = 0; j < m; j++) {
        double *row = buf + (dir > 0 ? j : m - 1 - j) * w + o;
        double x = row[0];
        double y = b0 * x + s1;
        s1 = b1 * x - a1 * y + s2;
        s2 = b2 * x - a2 * y;
        row[0] = y;
    }
}

/* Every section forward, then backward, over lanes [0, w) of the interleaved buffer. */
static void kin_filter_lanes_all(const kin_filter *f, double *buf, size_t m, size_t w, int dir)
{
    for (size_t k = 0; k < f->nsec; k++) {
        size_t o = 0;
        for (; o + 6 <= w; o += 6)
            kin_filter_lanes_pass6(f->b[k], f->a[k], buf, m, w, o, dir);
        for (; o + 3 <= w; o += 3)
            kin_filter_lanes_pass3(f->b[k], f->a[k], buf, m, w, o, dir);
        for (; o < w; o++)
            kin_filter_lanes_pass1(f->b[k], f->a[k], buf, m, w, o, dir);
    }
}

/* Filters the run [s, s+len) of every coordinate of nsig xyz signals x[g], as
 * kin_filter_one_run would each channel, row by row (lane 3 g + c of row i is coordinate c
 * of signal g).  A frame of the run whose filtered values are not all
 * finite (a value near the largest double can overflow) is made invalid, as
 * kin_filter_run_strided's last check does. */
static void kin_filter_lanes_run(kin_filter *f, double *const *x, unsigned char *const *valid, size_t nsig, size_t s,
                                 size_t len)
{
    const size_t ncomp = 3; /* a constant, so the loops over the coordinates unroll */
    const size_t p = f->pad, m = len + 2 * p, w = nsig * ncomp;
    double *buf = f->work;
    for (size_t i = 0; i < len; i++) {
        double *row = buf + (p + i) * w;
        for (size_t g = 0; g < nsig; g++)
            for (size_t c = 0; c < ncomp; c++)
                row[g * ncomp + c] = x[g][(s + i) * ncomp + c];
    }
    for (size_t k = 1; k <= p; k++) {
        double *lo = buf + (p - k) * w, *hi = buf + (p + len - 1 + k) * w;
        for (size_t g = 0; g < nsig; g++)
            for (size_t c = 0; c < ncomp; c++) {
                const double *xc = x[g] + c;
                lo[g * ncomp + c] = 2.0 * xc[s * ncomp] - xc[(s + k) * ncomp];
                hi[g * ncomp + c] = 2.0 * xc[(s + len - 1) * ncomp] - xc[(s + len - 1 - k) * ncomp];
            }
    }
    kin_filter_lanes_all(f, buf, m, w, +1);
    kin_filter_lanes_all(f, buf, m, w, -1);
    for (size_t i = 0; i < len; i++) {
        const double *row = buf + (p + i) * w;
        for (size_t g = 0; g < nsig; g++) {
            double *xi = x[g] + (s + i) * ncomp;
            int ok = 1;
            for (size_t c = 0; c < ncomp; c++) {
                xi[c] = row[g * ncomp + c];
                ok &= isfinite(xi[c]) != 0;
            }
            if (!ok) {
                for (size_t c = 0; c < ncomp; c++)
                    xi[c] = NAN;
                if (valid[g])
                    valid[g][s + i] = 0;
            }
        }
    }
}

/* Grows the mask buffer to m bytes. */
static int kin_filter_reserve_mask(kin_filter *f, size_t m)
{
    if (m <= f->mask_cap)
        return KIN_FILTER_OK;
    unsigned char *w = realloc(f->mask, m);
    if (!w)
        return KIN_FILTER_ENOMEM;
    f->mask = w;
    f->mask_cap = m;
    return KIN_FILTER_OK;
}

/* mask[i] = kin_filter_frame_valid(x, 3, 3, valid, i) of an xyz signal, without its branches. */
static void kin_filter_mask_of(const double *x, const unsigned char *valid, size_t n, unsigned char *mask)
{
    const size_t ncomp = 3;
    for (size_t i = 0; i < n; i++) {
        int ok = !valid || valid[i];
        for (size_t c = 0; c < ncomp; c++)
            ok &= isfinite(x[i * ncomp + c]) != 0;
        mask[i] = (unsigned char)ok;
    }
}

/* Filters nsig xyz signals valid at the same frames, mask[i] being
 * kin_filter_frame_valid of every one of them at frame i, as kin_filter_run_strided would
 * each: the same runs filtered, the same dropped, the same samples set to NaN. */
static int kin_filter_run_group(kin_filter *f, double *const *x, size_t nsig, unsigned char *const *valid, size_t n,
                                const unsigned char *mask, kin_filter_stats *stats)
{
    const size_t ncomp = 3;
    kin_filter_stats st = {0, 0, 0};
    size_t stride = ncomp;
    if (f->nsec) {
        size_t p = f->pad;
        if (n > SIZE_MAX - 2 * p || n + 2 * p > SIZE_MAX / (nsig * ncomp))
            return KIN_FILTER_ENOMEM;
        int rc = kin_filter_reserve(f, (n + 2 * p) * nsig * ncomp);
        if (rc)
            return rc;
        size_t i = 0;
        while (i < n) {
            if (!mask[i]) {
                i++;
                continue;
            }
            size_t s = i;
            while (i < n && mask[i])
                i++;
            size_t len = i - s;
            if (len < p + 1) {
                for (size_t g = 0; g < nsig; g++)
                    for (size_t j = s; j < i; j++) {
                        for (size_t c = 0; c < ncomp; c++)
                            x[g][j * stride + c] = NAN;
                        if (valid[g])
                            valid[g][j] = 0;
                    }
                st.runs_dropped++;
                st.frames_dropped += len;
                continue;
            }
            kin_filter_lanes_run(f, x, valid, nsig, s, len);
            st.runs_filtered++;
        }
    }
    /* The frames invalid before filtering (the filtered ones were checked as they were
     * written, the dropped ones are NaN already). */
    for (size_t g = 0; g < nsig; g++) {
        for (size_t i = 0; i < n; i++) {
            if (mask[i])
                continue;
            for (size_t c = 0; c < ncomp; c++)
                x[g][i * stride + c] = NAN;
            if (valid[g])
                valid[g][i] = 0;
        }
        if (stats)
            stats[g] = st;
    }
    return KIN_FILTER_OK;
}

static int kin_filter_run_strided(kin_filter *f, double *x, size_t ncomp, unsigned char *valid,
                                size_t n, kin_filter_stats *stats)
{
    if (!f || !x || n == 0)
        return KIN_FILTER_EINVAL;
    if (ncomp == 3) {
        int rc = kin_filter_reserve_mask(f, n);
        if (rc)
            return rc;
        kin_filter_mask_of(x, valid, n, f->mask);
        return kin_filter_run_group(f, &x, 1, &valid, n, f->mask, stats);
    }
    kin_filter_stats st = {0, 0, 0};
    size_t stride = ncomp;
    if (f->nsec) {
        size_t p = f->pad;
        if (n > SIZE_MAX - 2 * p)
            return KIN_FILTER_ENOMEM;
        int rc = kin_filter_reserve(f, n + 2 * p);
        if (rc)
            return rc;
        size_t i = 0;
        while (i < n) {
            if (!kin_filter_frame_valid(x, stride, ncomp, valid, i)) {
                i++;
                continue;
            }
            size_t s = i;
            while (i < n && kin_filter_frame_valid(x, stride, ncomp, valid, i))
                i++;
            size_t len = i - s;
            if (len < p + 1) {
                for (size_t j = s; j < i; j++) {
                    for (size_t c = 0; c < ncomp; c++)
                        x[j * stride + c] = NAN;
                    if (valid)
                        valid[j] = 0;
                }
                st.runs_dropped++;
                st.frames_dropped += len;
                continue;
            }
            for (size_t c = 0; c < ncomp; c++)
                kin_filter_one_run(f, x, stride, c, s, len);
            st.runs_filtered++;
        }
    }
    for (size_t i = 0; i < n; i++) {
        if (kin_filter_frame_valid(x, stride, ncomp, valid, i))
            continue;
        for (size_t c = 0; c < ncomp; c++)
            x[i * stride + c] = NAN;
        if (valid)
            valid[i] = 0;
    }
    if (stats)
        *stats = st;
    return KIN_FILTER_OK;
}

int kin_filter_run(kin_filter *f, double *x, unsigned char *valid, size_t n, kin_filter_stats *stats)
{
    return kin_filter_run_strided(f, x, 1, valid, n, stats);
}

int kin_filter_run_xyz(kin_filter *f, double *xyz, unsigned char *valid, size_t n,
                     kin_filter_stats *stats)
{
    if (n > SIZE_MAX / 3)
        return KIN_FILTER_ENOMEM;
    return kin_filter_run_strided(f, xyz, 3, valid, n, stats);
}

int kin_filter_run_xyz_many(kin_filter *f, double *const *xyz, unsigned char *const *valid, size_t count, size_t n,
                            kin_filter_stats *stats)
{
    if (!f || !xyz || !valid || count == 0 || n == 0)
        return KIN_FILTER_EINVAL;
    if (count > KIN_FILTER_MANY_MAX)
        return KIN_FILTER_EINVAL;
    for (size_t g = 0; g < count; g++)
        if (!xyz[g])
            return KIN_FILTER_EINVAL;
    if (n > SIZE_MAX / 3)
        return KIN_FILTER_ENOMEM;
    if (n > SIZE_MAX / count)
        return KIN_FILTER_ENOMEM;
    int rc = kin_filter_reserve_mask(f, count * n);
    if (rc)
        return rc;
    for (size_t g = 0; g < count; g++)
        kin_filter_mask_of(xyz[g], valid[g], n, f->mask + g * n);
    /* Signals valid at the same frames go together (in order: the first with every later one
     * that agrees with it, at most KIN_FILTER_LANES / 3 at a time); the rest one by one. */
    unsigned char grouped[KIN_FILTER_MANY_MAX] = {0};
    for (size_t g = 0; g < count; g++) {
        if (grouped[g])
            continue;
        double *gx[KIN_FILTER_LANES / 3];
        unsigned char *gv[KIN_FILTER_LANES / 3];
        size_t gi[KIN_FILTER_LANES / 3], k = 0;
        gx[k] = xyz[g];
        gv[k] = valid[g];
        gi[k++] = g;
        grouped[g] = 1;
        for (size_t h = g + 1; h < count && k < KIN_FILTER_LANES / 3; h++) {
            if (grouped[h] || memcmp(f->mask + g * n, f->mask + h * n, n))
                continue;
            gx[k] = xyz[h];
            gv[k] = valid[h];
            gi[k++] = h;
            grouped[h] = 1;
        }
        kin_filter_stats st[KIN_FILTER_LANES / 3];
        rc = kin_filter_run_group(f, gx, k, gv, n, f->mask + g * n, st);
        if (rc)
            return rc;
        for (size_t q = 0; stats && q < k; q++)
            stats[gi[q]] = st[q];
    }
    return KIN_FILTER_OK;
}
