/* deriv.c - central-difference and smoothing-spline derivatives, NaN-aware
 * (MODEL.md section 6, dissertation Eq. 89/91); formulas and end rules in deriv.h. */
#include "kin/deriv.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

struct kin_deriv_ws {
    size_t n_max;
    double *d, *l1, *l2, *z; /* LDL^T factors and the solve vector, n_max each */
};

static const char *const kin_deriv_messages[KIN_DERIV_ECOUNT] = {
    [KIN_DERIV_OK] = "success",
    [KIN_DERIV_EINVAL] = "invalid argument (NULL pointer or empty signal)",
    [KIN_DERIV_ESTEP] = "sample interval or rate not positive and finite",
    [KIN_DERIV_EEND] = "unknown end rule",
    [KIN_DERIV_ELAMBDA] = "smoothing parameter or cutoff negative or not finite",
    [KIN_DERIV_ESIZE] = "signal longer than the workspace",
    [KIN_DERIV_ENOMEM] = "out of memory or size overflow",
};

const char *kin_deriv_strerror(int status)
{
    if (status < 0 || status >= KIN_DERIV_ECOUNT || !kin_deriv_messages[status])
        return "unknown derivative status";
    return kin_deriv_messages[status];
}

/* Central differences over the valid run x[0..m-1]. */
static void kin_deriv_central_run(const double *x, size_t m, double h, kin_deriv_end_rule end,
                                  double *d1, double *d2)
{
    const double h2 = h * h;
    for (size_t i = 1; i + 1 < m; i++) {
        if (d1)
            d1[i] = (x[i + 1] - x[i - 1]) / (2.0 * h);
        if (d2)
            d2[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / h2;
    }
    size_t e = m - 1;
    if (end == KIN_DERIV_END_NAN || m == 1) {
        if (d1)
            d1[0] = d1[e] = NAN;
        if (d2)
            d2[0] = d2[e] = NAN;
        return;
    }
    if (m == 2) {
        if (d1)
            d1[0] = d1[1] = (x[1] - x[0]) / h;
        if (d2)
            d2[0] = d2[1] = NAN;
        return;
    }
    if (d1) {
        d1[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * h);
        d1[e] = (3.0 * x[e] - 4.0 * x[e - 1] + x[e - 2]) / (2.0 * h);
    }
    if (d2) {
        if (m == 3) {
            d2[0] = d2[2] = (x[0] - 2.0 * x[1] + x[2]) / h2;
        } else {
            d2[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / h2;
            d2[e] = (2.0 * x[e] - 5.0 * x[e - 1] + 4.0 * x[e - 2] - x[e - 3]) / h2;
        }
    }
}

int kin_deriv_central(const double *x, size_t n, double h, kin_deriv_end_rule end, double *d1,
                      double *d2)
{
    if (!x || n == 0 || (!d1 && !d2))
        return KIN_DERIV_EINVAL;
    if (!isfinite(h) || h <= 0.0)
        return KIN_DERIV_ESTEP;
    if (end != KIN_DERIV_END_ONE_SIDED && end != KIN_DERIV_END_NAN)
        return KIN_DERIV_EEND;
    size_t i = 0;
    while (i < n) {
        if (!isfinite(x[i])) {
            if (d1)
                d1[i] = NAN;
            if (d2)
                d2[i] = NAN;
            i++;
            continue;
        }
        size_t s = i;
        while (i < n && isfinite(x[i]))
            i++;
        kin_deriv_central_run(x + s, i - s, h, end, d1 ? d1 + s : NULL, d2 ? d2 + s : NULL);
    }
    return KIN_DERIV_OK;
}

int kin_deriv_ws_alloc(kin_deriv_ws **out, size_t n_max)
{
    if (!out)
        return KIN_DERIV_EINVAL;
    *out = NULL;
    if (n_max == 0)
        return KIN_DERIV_EINVAL;
    if (n_max > SIZE_MAX / (4 * sizeof(double)))
        return KIN_DERIV_ENOMEM;
    kin_deriv_ws *ws = calloc(1, sizeof *ws);
    if (!ws)
        return KIN_DERIV_ENOMEM;
    ws->n_max = n_max;
    ws->d = malloc(4 * n_max * sizeof(double));
    if (!ws->d) {
        free(ws);
        return KIN_DERIV_ENOMEM;
    }
    ws->l1 = ws->d + n_max;
    ws->l2 = ws->l1 + n_max;
    ws->z = ws->l2 + n_max;
    *out = ws;
    return KIN_DERIV_OK;
}

void kin_deriv_ws_free(kin_deriv_ws *ws)
{
    if (!ws)
        return;
    free(ws->d);
    free(ws);
}

/* Smoothing spline over the valid run x[0..m-1], m >= 2. */
static void kin_deriv_spline_run(kin_deriv_ws *ws, const double *x, size_t m, double h,
                                 double lam, double *s, double *d1, double *d2)
{
    if (m == 2) {
        double slope = (x[1] - x[0]) / h;
        for (size_t i = 0; i < 2; i++) {
            if (s)
                s[i] = x[i];
            if (d1)
                d1[i] = slope;
            if (d2)
                d2[i] = 0.0;
        }
        return;
    }
    /* gamma_1..gamma_{m-2} -> index j = 0..k-1; the matrix R + lambda Q^T Q has constant
     * diagonals for uniform knots. */
    size_t k = m - 2;
    const double a0 = 2.0 * h / 3.0 + 6.0 * lam / (h * h);
    const double a1 = h / 6.0 - 4.0 * lam / (h * h);
    const double a2 = lam / (h * h);
    double *d = ws->d, *l1 = ws->l1, *l2 = ws->l2, *z = ws->z;
    for (size_t j = 0; j < k; j++) {
        double dj = a0;
        if (j >= 1)
            dj -= l1[j - 1] * l1[j - 1] * d[j - 1];
        if (j >= 2)
            dj -= l2[j - 2] * l2[j - 2] * d[j - 2];
        d[j] = dj;
        double v = a1;
        if (j >= 1)
            v -= l2[j - 1] * l1[j - 1] * d[j - 1];
        l1[j] = v / dj;
        l2[j] = a2 / dj;
    }
    for (size_t j = 0; j < k; j++) {
        double v = (x[j] - 2.0 * x[j + 1] + x[j + 2]) / h; /* (Q^T x)_j */
        if (j >= 1)
            v -= l1[j - 1] * z[j - 1];
        if (j >= 2)
            v -= l2[j - 2] * z[j - 2];
        z[j] = v;
    }
    for (size_t j = 0; j < k; j++)
        z[j] /= d[j];
    for (size_t jj = k; jj-- > 0;) {
        double v = z[jj];
        if (jj + 1 < k)
            v -= l1[jj] * z[jj + 1];
        if (jj + 2 < k)
            v -= l2[jj] * z[jj + 2];
        z[jj] = v; /* now gamma_{jj+1} */
    }
#define KIN_GAMMA(i) ((i) == 0 || (i) == m - 1 ? 0.0 : z[(i) - 1])
    /* Smoothed values are needed for d1 even when the caller did not ask for s; d holds
     * them after the factorisation is no longer needed (d has n_max >= m entries). */
    double *sv = s ? s : d;
    for (size_t i = 0; i < m; i++) {
        double qg = -2.0 * KIN_GAMMA(i);
        if (i >= 1)
            qg += KIN_GAMMA(i - 1);
        if (i + 1 < m)
            qg += KIN_GAMMA(i + 1);
        sv[i] = x[i] - lam * qg / h;
    }
    if (d1) {
        for (size_t i = 0; i + 1 < m; i++)
            d1[i] = (sv[i + 1] - sv[i]) / h - h * (2.0 * KIN_GAMMA(i) + KIN_GAMMA(i + 1)) / 6.0;
        d1[m - 1] = (sv[m - 1] - sv[m - 2]) / h +
                    h * (KIN_GAMMA(m - 2) + 2.0 * KIN_GAMMA(m - 1)) / 6.0;
    }
    if (d2)
        for (size_t i = 0; i < m; i++)
            d2[i] = KIN_GAMMA(i);
#undef KIN_GAMMA
}

int kin_deriv_smoothing_spline(kin_deriv_ws *ws, const double *x, size_t n, double h,
                               double lambda, double *s, double *d1, double *d2)
{
    if (!ws || !x || n == 0)
        return KIN_DERIV_EINVAL;
    if (n > ws->n_max)
        return KIN_DERIV_ESIZE;
    if (!isfinite(h) || h <= 0.0)
        return KIN_DERIV_ESTEP;
    if (!isfinite(lambda) || lambda < 0.0)
        return KIN_DERIV_ELAMBDA;
    size_t i = 0;
    while (i < n) {
        if (!isfinite(x[i])) {
            if (s)
                s[i] = NAN;
            if (d1)
                d1[i] = NAN;
            if (d2)
                d2[i] = NAN;
            i++;
            continue;
        }
        size_t b = i;
        while (i < n && isfinite(x[i]))
            i++;
        size_t m = i - b;
        if (m == 1) {
            if (s)
                s[b] = NAN;
            if (d1)
                d1[b] = NAN;
            if (d2)
                d2[b] = NAN;
            continue;
        }
        kin_deriv_spline_run(ws, x + b, m, h, lambda, s ? s + b : NULL, d1 ? d1 + b : NULL,
                             d2 ? d2 + b : NULL);
    }
    return KIN_DERIV_OK;
}

int kin_deriv_spline_lambda(double cutoff_hz, double rate_hz, double *lambda)
{
    if (!lambda)
        return KIN_DERIV_EINVAL;
    if (!isfinite(rate_hz) || rate_hz <= 0.0)
        return KIN_DERIV_ESTEP;
    if (!isfinite(cutoff_hz) || cutoff_hz <= 0.0)
        return KIN_DERIV_ELAMBDA;
    double w = 2.0 * M_PI * cutoff_hz;
    *lambda = rate_hz / (w * w * w * w);
    return KIN_DERIV_OK;
}
