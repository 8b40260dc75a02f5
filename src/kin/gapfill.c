/* gapfill.c - cubic-spline gap filling of marker signals (MODEL.md section 6); the rule for
 * which gaps are filled, from which frames, and what happens at the ends is in gapfill.h. */
#include "kin/gapfill.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

static const char *const kin_gap_messages[KIN_GAPFILL_ECOUNT] = {
    [KIN_GAPFILL_OK] = "success",
    [KIN_GAPFILL_EINVAL] = "invalid argument (NULL signal or empty signal)",
    [KIN_GAPFILL_ENOMEM] = "out of memory or size overflow",
    [KIN_GAPFILL_EGSL] = "GSL interpolation failed",
};

const char *kin_gapfill_strerror(int status)
{
    if (status < 0 || status >= KIN_GAPFILL_ECOUNT || !kin_gap_messages[status])
        return "unknown gap-fill status";
    return kin_gap_messages[status];
}

static int kin_gapfill_frame_valid(const double *x, size_t ncomp, const unsigned char *valid,
                               size_t i)
{
    if (valid && !valid[i])
        return 0;
    for (size_t c = 0; c < ncomp; c++)
        if (!isfinite(x[i * ncomp + c]))
            return 0;
    return 1;
}

/* Fills frames [g0, g1) of every component from the support frames t[0..m-1]. */
static int kin_gapfill_spline(double *x, size_t ncomp, const double *t, size_t m, size_t g0,
                          size_t g1)
{
    double y[2 * KIN_GAPFILL_SUPPORT];
    gsl_interp *ip = gsl_interp_alloc(gsl_interp_cspline, m);
    if (!ip)
        return KIN_GAPFILL_ENOMEM;
    int rc = KIN_GAPFILL_OK;
    for (size_t c = 0; c < ncomp && rc == KIN_GAPFILL_OK; c++) {
        for (size_t k = 0; k < m; k++)
            y[k] = x[(size_t)t[k] * ncomp + c];
        if (gsl_interp_init(ip, t, y, m) != GSL_SUCCESS) {
            rc = KIN_GAPFILL_EGSL;
            break;
        }
        for (size_t i = g0; i < g1; i++) {
            double v;
            if (gsl_interp_eval_e(ip, t, y, (double)i, NULL, &v) != GSL_SUCCESS) {
                rc = KIN_GAPFILL_EGSL;
                break;
            }
            x[i * ncomp + c] = v;
        }
    }
    gsl_interp_free(ip);
    return rc;
}

static int kin_gapfill_fill_strided(double *x, size_t ncomp, unsigned char *valid, size_t n,
                                size_t max_gap, kin_gapfill_stats *stats)
{
    if (!x || n == 0)
        return KIN_GAPFILL_EINVAL;
    unsigned char *orig = malloc(n);
    if (!orig)
        return KIN_GAPFILL_ENOMEM;
    for (size_t i = 0; i < n; i++)
        orig[i] = (unsigned char)kin_gapfill_frame_valid(x, ncomp, valid, i);

    kin_gapfill_stats st = {0, 0, 0, 0, 0, 0};
    int rc = KIN_GAPFILL_OK;
    size_t i = 0;
    while (i < n && rc == KIN_GAPFILL_OK) {
        if (orig[i]) {
            i++;
            continue;
        }
        size_t g0 = i;
        while (i < n && !orig[i])
            i++;
        size_t g1 = i, len = g1 - g0;
        int filled = 0;
        if (g0 == 0 || g1 == n) {
            st.edge_gaps++;
        } else if (len <= max_gap) {
            size_t nl = 0, nr = 0;
            while (nl < KIN_GAPFILL_SUPPORT && nl < g0 && orig[g0 - 1 - nl])
                nl++;
            while (nr < KIN_GAPFILL_SUPPORT && g1 + nr < n && orig[g1 + nr])
                nr++;
            if (nl < KIN_GAPFILL_MIN_SUPPORT || nr < KIN_GAPFILL_MIN_SUPPORT) {
                st.unsupported_gaps++;
            } else {
                double t[2 * KIN_GAPFILL_SUPPORT];
                size_t m = 0;
                for (size_t k = nl; k > 0; k--)
                    t[m++] = (double)(g0 - k);
                for (size_t k = 0; k < nr; k++)
                    t[m++] = (double)(g1 + k);
                rc = kin_gapfill_spline(x, ncomp, t, m, g0, g1);
                filled = rc == KIN_GAPFILL_OK;
            }
        }
        if (filled) {
            st.gaps_filled++;
            st.frames_filled += len;
            if (valid)
                for (size_t j = g0; j < g1; j++)
                    valid[j] = 1;
        } else {
            st.gaps_left++;
            st.frames_left += len;
            for (size_t j = g0; j < g1; j++) {
                for (size_t c = 0; c < ncomp; c++)
                    x[j * ncomp + c] = NAN;
                if (valid)
                    valid[j] = 0;
            }
        }
    }
    free(orig);
    if (rc == KIN_GAPFILL_OK && stats)
        *stats = st;
    return rc;
}

int kin_gapfill_fill(double *x, unsigned char *valid, size_t n, size_t max_gap,
                 kin_gapfill_stats *stats)
{
    return kin_gapfill_fill_strided(x, 1, valid, n, max_gap, stats);
}

int kin_gapfill_fill_xyz(double *xyz, unsigned char *valid, size_t n, size_t max_gap,
                     kin_gapfill_stats *stats)
{
    if (n > SIZE_MAX / (3 * sizeof(double)))
        return KIN_GAPFILL_ENOMEM;
    return kin_gapfill_fill_strided(xyz, 3, valid, n, max_gap, stats);
}
