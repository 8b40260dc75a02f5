/* cycle.c - pitch-cycle normalisation (MODEL.md section 7): time maps (linear FC..MIR, or
 * piecewise linear through the four landmarks) and NaN-aware cubic-spline evaluation over
 * runs of valid samples, as stated in cycle.h. */
#include "kin/cycle.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

static const char *const kin_cycle_messages[KIN_CYCLE_ECOUNT] = {
    [KIN_CYCLE_OK] = "success",
    [KIN_CYCLE_EINVAL] = "invalid argument (NULL pointer, empty signal or fewer than 2 output points)",
    [KIN_CYCLE_EORDER] = "events not in the order FC <= MER <= BR <= MIR with FC < MIR inside the signal",
    [KIN_CYCLE_EPCT] = "registration percentages not 0 < MER < BR < 100",
    [KIN_CYCLE_ENOMEM] = "out of memory",
    [KIN_CYCLE_EGSL] = "GSL interpolation failed",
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

/* The spline of the current run [r0, r1) and the arrays it was built from. */
typedef struct {
    gsl_interp *ip;
    size_t r0, r1;
    double *t;   /* frame positions of the run, n doubles of room */
} kin_cycle_run;

static void kin_cycle_run_clear(kin_cycle_run *r)
{
    gsl_interp_free(r->ip);
    r->ip = NULL;
    r->r0 = r->r1 = 0;
}

/* Value of x at frame position t (0 <= t <= n - 1) into *v (NaN when invalid). */
static int kin_cycle_eval(const double *x, size_t n, double t, kin_cycle_run *run, double *v)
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
    if (!run->ip || i0 < run->r0 || i0 + 1 >= run->r1) {
        kin_cycle_run_clear(run);
        size_t r0 = i0, r1 = i0 + 2;
        while (r0 > 0 && isfinite(x[r0 - 1]))
            r0--;
        while (r1 < n && isfinite(x[r1]))
            r1++;
        if (r1 - r0 < 3) {
            *v = NAN;
            return KIN_CYCLE_OK;
        }
        run->ip = gsl_interp_alloc(gsl_interp_cspline, r1 - r0);
        if (!run->ip)
            return KIN_CYCLE_ENOMEM;
        for (size_t i = r0; i < r1; i++)
            run->t[i - r0] = (double)i;
        if (gsl_interp_init(run->ip, run->t, x + r0, r1 - r0) != GSL_SUCCESS) {
            kin_cycle_run_clear(run);
            return KIN_CYCLE_EGSL;
        }
        run->r0 = r0;
        run->r1 = r1;
    }
    if (gsl_interp_eval_e(run->ip, run->t, x + run->r0, t, NULL, v) != GSL_SUCCESS)
        return KIN_CYCLE_EGSL;
    return KIN_CYCLE_OK;
}

/* Evaluates x at the frame positions given by the landmark map (lp percentages, lf
 * frames, nl landmarks, lp strictly increasing from 0 to 100). */
static int kin_cycle_map(const double *x, size_t n, const double *lp, const double *lf, size_t nl,
                         double *out, size_t n_out)
{
    if (n > SIZE_MAX / sizeof(double))
        return KIN_CYCLE_ENOMEM;
    kin_cycle_run run = {NULL, 0, 0, malloc(n * sizeof(double))};
    if (!run.t)
        return KIN_CYCLE_ENOMEM;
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
        rc = kin_cycle_eval(x, n, t, &run, &out[j]);
    }
    kin_cycle_run_clear(&run);
    free(run.t);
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

int kin_cycle_normalise(const double *x, size_t n, const kin_cycle_events *ev, double *out,
                        size_t n_out)
{
    int rc = kin_cycle_check(x, n, ev, out, n_out);
    if (rc)
        return rc;
    const double lp[2] = {0.0, 100.0}, lf[2] = {(double)ev->fc, (double)ev->mir};
    return kin_cycle_map(x, n, lp, lf, 2, out, n_out);
}

int kin_cycle_register(const double *x, size_t n, const kin_cycle_events *ev, double pct_mer,
                       double pct_br, double *out, size_t n_out)
{
    int rc = kin_cycle_check(x, n, ev, out, n_out);
    if (rc)
        return rc;
    if (!isfinite(pct_mer) || !isfinite(pct_br) || !(pct_mer > 0.0) || !(pct_br > pct_mer) ||
        !(pct_br < 100.0))
        return KIN_CYCLE_EPCT;
    const double lp[4] = {0.0, pct_mer, pct_br, 100.0};
    const double lf[4] = {(double)ev->fc, (double)ev->mer, (double)ev->br, (double)ev->mir};
    return kin_cycle_map(x, n, lp, lf, 4, out, n_out);
}
