/* cycle.c - pitch-cycle normalisation (MODEL.md section 7): time maps (linear FC..MIR, or
 * piecewise linear through the four landmarks) and NaN-aware cubic-spline evaluation over
 * runs of valid samples, as stated in cycle.h. */
#include "kin/cycle.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

static const char *const kin_cycle_messages[KIN_CYCLE_ECOUNT] = {
    [KIN_CYCLE_OK] = "success",
    [KIN_CYCLE_EINVAL] = "invalid argument (NULL pointer, empty signal or fewer than 2 output points)",
    [KIN_CYCLE_EORDER] = "events not in the order FC <= MER <= BR <= MIR with FC < MIR inside the signal",
    [KIN_CYCLE_EPCT] = "registration percentages not 0 < MER < BR < 100",
    [KIN_CYCLE_ENOMEM] = "out of memory",
};

const char *kin_cycle_strerror(int status)
{
    if (status < 0 || status >= KIN_CYCLE_ECOUNT || !kin_cycle_messages[status])
        return "unknown cycle status";
    return kin_cycle_messages[status];
}

static int kin_cycle_order_ok(const kin_cycle_events *ev)
{
    return ev->fc <= ev->mer && ev->mer <= ev->br && ev->br <= ev->mir && ev->fc < ev->mir;
}

int kin_cycle_event_pct(const kin_cycle_events *ev, double *pct_mer, double *pct_br)
{
    if (!ev)
        return KIN_CYCLE_EINVAL;
    if (!kin_cycle_order_ok(ev))
        return KIN_CYCLE_EORDER;
    double span = (double)(ev->mir - ev->fc);
    if (pct_mer)
        *pct_mer = 100.0 * (double)(ev->mer - ev->fc) / span;
    if (pct_br)
        *pct_br = 100.0 * (double)(ev->br - ev->fc) / span;
    return KIN_CYCLE_OK;
}

/* The natural cubic spline through a run of unit-spaced samples, written out as GSL's
 * gsl_interp_cspline computes it (the same operations in the same order, so the same bits;
 * test_cycle compares the two on every run length up to 400 and random data): the
 * system's right-hand side g_i = 3 ((y[i+2] - y[i+1]) - (y[i+1] - y[i])) (GSL's h_i = 1 and
 * 1 / h_i = 1 exactly), the symmetric tridiagonal system diag 4, off-diagonal 1 solved by
 * GSL's LDL^t (alpha_0 = 4, gamma_i = 1 / alpha_i, alpha_i = 4 - gamma_{i-1}), the natural
 * ends c_0 = c_{N+1} = 0.  With unit spacing alpha and gamma depend on the position alone,
 * not on the data or the run's length, so the workspace computes them once for every run
 * and column that follows (GSL recomputes them per run, with four allocations). */
struct kin_cycle_ws {
    double *alpha, *gamma; /* the factorisation, entries 0 .. have - 1 */
    size_t have;
    double *z, *c;         /* a run's forward sweep and its second-derivative coefficients */
    size_t cap;            /* room of every array */
    size_t r0, r1;         /* the run the coefficients c belong to (r1 = 0: none) */
    const double *x;       /* the signal they were computed for */
};

kin_cycle_ws *kin_cycle_ws_alloc(void)
{
    return calloc(1, sizeof(kin_cycle_ws));
}

void kin_cycle_ws_free(kin_cycle_ws *ws)
{
    if (!ws)
        return;
    free(ws->alpha);
    free(ws->gamma);
    free(ws->z);
    free(ws->c);
    free(ws);
}

/* Room for runs of n samples.  Returns 0 or -1 (out of memory; ws unchanged in use). */
static int ws_reserve(kin_cycle_ws *ws, size_t n)
{
    if (n <= ws->cap)
        return 0;
    if (n > SIZE_MAX / sizeof(double))
        return -1;
    double *arr[4] = {ws->alpha, ws->gamma, ws->z, ws->c};
    for (int k = 0; k < 4; k++) {
        double *p = realloc(arr[k], n * sizeof(double));
        if (!p) {
            ws->alpha = arr[0], ws->gamma = arr[1], ws->z = arr[2], ws->c = arr[3];
            return -1;
        }
        arr[k] = p;
    }
    ws->alpha = arr[0], ws->gamma = arr[1], ws->z = arr[2], ws->c = arr[3];
    ws->cap = n;
    return 0;
}

/* The coefficients of the spline through y[0 .. size-1] (size >= 3) into ws->c[0 .. size-1]. */
static void spline_init(kin_cycle_ws *ws, const double *y, size_t size)
{
    const size_t N = size - 2; /* GSL's sys_size */
    double *alpha = ws->alpha, *gamma = ws->gamma, *z = ws->z, *c = ws->c;
    if (ws->have == 0) {
        alpha[0] = 4.0;
        gamma[0] = 1.0 / alpha[0];
        ws->have = 1;
    }
    for (size_t i = ws->have; i < N; i++) {
        alpha[i] = 4.0 - 1.0 * gamma[i - 1];
        gamma[i] = 1.0 / alpha[i];
        ws->have = i + 1;
    }
    c[0] = 0.0;
    c[size - 1] = 0.0;
    if (N == 1) {
        c[1] = 3.0 * ((y[2] - y[1]) * 1.0 - (y[1] - y[0]) * 1.0) / 4.0;
        return;
    }
    /* GSL's last alpha is 4 - gamma_{N-2}, the loop's own formula: alpha[N - 1] as cached. */
    z[0] = 3.0 * ((y[2] - y[1]) * 1.0 - (y[1] - y[0]) * 1.0);
    for (size_t i = 1; i < N; i++) {
        const double g = 3.0 * ((y[i + 2] - y[i + 1]) * 1.0 - (y[i + 1] - y[i]) * 1.0);
        z[i] = g - gamma[i - 1] * z[i - 1];
    }
    double *x = c + 1; /* the solution, c_1 .. c_N */
    x[N - 1] = z[N - 1] / alpha[N - 1];
    for (size_t i = N - 1; i-- > 0;)
        x[i] = z[i] / alpha[i] - gamma[i] * x[i + 1];
}

/* Value of x at frame position t (0 <= t <= n - 1) into *v (NaN when invalid). */
static int kin_cycle_eval(const double *x, size_t n, double t, kin_cycle_ws *run, double *v)
{
    size_t i0 = (size_t)floor(t);
    if (i0 >= n)
        i0 = n - 1;
    int whole = (double)i0 == t;
    if (!isfinite(x[i0]) || (!whole && (i0 + 1 >= n || !isfinite(x[i0 + 1])))) {
        *v = NAN;
        return KIN_CYCLE_OK;
    }
    if (whole) {
        *v = x[i0];
        return KIN_CYCLE_OK;
    }
    if (run->x != x || !run->r1 || i0 < run->r0 || i0 + 1 >= run->r1) {
        run->x = NULL;
        run->r1 = 0;
        size_t r0 = i0, r1 = i0 + 2;
        while (r0 > 0 && isfinite(x[r0 - 1]))
            r0--;
        while (r1 < n && isfinite(x[r1]))
            r1++;
        if (r1 - r0 < 3) {
            *v = NAN;
            return KIN_CYCLE_OK;
        }
        if (ws_reserve(run, r1 - r0))
            return KIN_CYCLE_ENOMEM;
        spline_init(run, x + r0, r1 - r0);
        run->x = x;
        run->r0 = r0;
        run->r1 = r1;
    }
    /* GSL's cspline_eval: the interval [index, index + 1] holding t, dx = 1. */
    const size_t index = i0 - run->r0;
    const double x_lo = (double)i0, x_hi = (double)(i0 + 1), dx = x_hi - x_lo;
    const double y_lo = x[i0], y_hi = x[i0 + 1], dy = y_hi - y_lo, delx = t - x_lo;
    const double c_i = run->c[index], c_ip1 = run->c[index + 1];
    const double b_i = (dy / dx) - dx * (c_ip1 + 2.0 * c_i) / 3.0;
    const double d_i = (c_ip1 - c_i) / (3.0 * dx);
    *v = y_lo + delx * (b_i + delx * (c_i + delx * d_i));
    return KIN_CYCLE_OK;
}

/* Evaluates x at the frame positions given by the landmark map (lp percentages, lf
 * frames, nl landmarks, lp strictly increasing from 0 to 100). */
static int kin_cycle_map(kin_cycle_ws *ws, const double *x, size_t n, const double *lp, const double *lf, size_t nl,
                         double *out, size_t n_out)
{
    ws->x = NULL; /* a new signal (the caller's buffer may hold new values at the same address) */
    ws->r1 = 0;
    int rc = KIN_CYCLE_OK;
    size_t seg = 0;
    for (size_t j = 0; j < n_out && rc == KIN_CYCLE_OK; j++) {
        double t;
        if (j == 0) {
            t = lf[0];
        } else if (j == n_out - 1) {
            t = lf[nl - 1];
        } else {
            double p = 100.0 * (double)j / (double)(n_out - 1);
            while (seg + 2 < nl && p > lp[seg + 1])
                seg++;
            t = lf[seg] + (p - lp[seg]) / (lp[seg + 1] - lp[seg]) * (lf[seg + 1] - lf[seg]);
        }
        rc = kin_cycle_eval(x, n, t, ws, &out[j]);
    }
    ws->x = NULL;
    ws->r1 = 0;
    return rc;
}

static int kin_cycle_check(const double *x, size_t n, const kin_cycle_events *ev,
                           const double *out, size_t n_out)
{
    if (!x || n == 0 || !ev || !out || n_out < 2)
        return KIN_CYCLE_EINVAL;
    if (!kin_cycle_order_ok(ev) || ev->mir >= n)
        return KIN_CYCLE_EORDER;
    return KIN_CYCLE_OK;
}

int kin_cycle_normalise_ws(kin_cycle_ws *ws, const double *x, size_t n, const kin_cycle_events *ev, double *out,
                           size_t n_out)
{
    int rc = kin_cycle_check(x, n, ev, out, n_out);
    if (rc)
        return rc;
    if (!ws)
        return KIN_CYCLE_EINVAL;
    const double lp[2] = {0.0, 100.0}, lf[2] = {(double)ev->fc, (double)ev->mir};
    return kin_cycle_map(ws, x, n, lp, lf, 2, out, n_out);
}

int kin_cycle_register_ws(kin_cycle_ws *ws, const double *x, size_t n, const kin_cycle_events *ev, double pct_mer,
                          double pct_br, double *out, size_t n_out)
{
    int rc = kin_cycle_check(x, n, ev, out, n_out);
    if (rc)
        return rc;
    if (!isfinite(pct_mer) || !isfinite(pct_br) || !(pct_mer > 0.0) || !(pct_br > pct_mer) ||
        !(pct_br < 100.0))
        return KIN_CYCLE_EPCT;
    if (!ws)
        return KIN_CYCLE_EINVAL;
    const double lp[4] = {0.0, pct_mer, pct_br, 100.0};
    const double lf[4] = {(double)ev->fc, (double)ev->mer, (double)ev->br, (double)ev->mir};
    return kin_cycle_map(ws, x, n, lp, lf, 4, out, n_out);
}

int kin_cycle_normalise(const double *x, size_t n, const kin_cycle_events *ev, double *out,
                        size_t n_out)
{
    kin_cycle_ws *ws = kin_cycle_ws_alloc();
    int rc = ws ? kin_cycle_normalise_ws(ws, x, n, ev, out, n_out) : KIN_CYCLE_ENOMEM;
    kin_cycle_ws_free(ws);
    return rc;
}

int kin_cycle_register(const double *x, size_t n, const kin_cycle_events *ev, double pct_mer,
                       double pct_br, double *out, size_t n_out)
{
    kin_cycle_ws *ws = kin_cycle_ws_alloc();
    int rc = ws ? kin_cycle_register_ws(ws, x, n, ev, pct_mer, pct_br, out, n_out) : KIN_CYCLE_ENOMEM;
    kin_cycle_ws_free(ws);
    return rc;
}
