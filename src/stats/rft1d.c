/* rft1d.c - 1-D random field theory (rft1d.h is the contract and lists the formulas). */
#include "stats/rft1d.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_cdf.h>

/* sqrt(4 ln 2) / (2 pi): the 1-D EC density's constant. */
#define STATS_RFT1D_RHO1_CONST 0.2650103635193969
/* Gamma(3/2) = sqrt(pi) / 2. */
#define STATS_RFT1D_GAMMA_3_2 0.88622692545275801
#define STATS_RFT1D_FOUR_LN2 2.772588722239781
/* Bisection steps of the threshold search (the bracket is at most [0, 1e3]). */
#define STATS_RFT1D_ISF_STEPS 200

static const char *const messages[STATS_RFT1D_STATUS_COUNT] = {
    "ok", "invalid argument (df, nodes, FWHM or alpha out of range)", "threshold search found no bracket"};

const char *stats_rft1d_strerror(int status)
{
    return status >= 0 && status < STATS_RFT1D_STATUS_COUNT ? messages[status] : "unknown status";
}

static int bad_df(double df) { return !(df > 0); }

/* P[T_df > u]; the normal for infinite df. */
static double t_sf(double u, double df) { return isinf(df) ? gsl_cdf_ugaussian_Q(u) : gsl_cdf_tdist_Q(u, df); }

int stats_rft1d_ec_density(double u, double df, double rho[2])
{
    if (!rho || bad_df(df) || isnan(u))
        return STATS_RFT1D_E_ARG;
    rho[0] = t_sf(u, df);
    rho[1] = isinf(df) ? STATS_RFT1D_RHO1_CONST * exp(-0.5 * u * u) : STATS_RFT1D_RHO1_CONST * pow(1 + u * u / df, (1 - df) / 2);
    return STATS_RFT1D_OK;
}

static int field_ok(const stats_rft1d_field *f) { return f && f->nodes >= 2 && f->fwhm > 0 && !bad_df(f->df); }

/* E[EC] and the floored densities at u. */
static int expected(const stats_rft1d_field *f, double u, double *ec, double rho[2])
{
    if (!field_ok(f))
        return STATS_RFT1D_E_ARG;
    int s = stats_rft1d_ec_density(u, f->df, rho);
    if (s)
        return s;
    rho[0] = fmax(rho[0], DBL_EPSILON);
    rho[1] = fmax(rho[1], DBL_EPSILON);
    double r1 = (double)(f->nodes - 1) / f->fwhm;
    *ec = rho[0] + r1 * rho[1];
    return STATS_RFT1D_OK;
}

int stats_rft1d_expected_ec(const stats_rft1d_field *f, double u, double *ec)
{
    double rho[2];
    return ec ? expected(f, u, ec, rho) : STATS_RFT1D_E_ARG;
}

int stats_rft1d_p_cluster(const stats_rft1d_field *f, double k_resels, double h, double *p)
{
    double ec, rho[2];
    if (!p || !(k_resels >= 0))
        return STATS_RFT1D_E_ARG;
    int s = expected(f, h, &ec, rho);
    if (s)
        return s;
    double pk = 1;
    if (k_resels > 0) {
        double ek = rho[0] / rho[1], beta = (STATS_RFT1D_GAMMA_3_2 / ek) * (STATS_RFT1D_GAMMA_3_2 / ek);
        pk = exp(-beta * k_resels * k_resels);
    }
    double P = pk == 0 ? 0 : 1 - exp(-(ec + DBL_EPSILON) * pk);
    if (k_resels == 0) {
        double p0 = t_sf(h, f->df);
        if (f->bonferroni)
            P = fmin(P, fmin(1, (double)f->nodes * p0));
        P = fmax(P, p0);
    }
    *p = P;
    return STATS_RFT1D_OK;
}

int stats_rft1d_sf(const stats_rft1d_field *f, double u, double *p) { return stats_rft1d_p_cluster(f, 0, u, p); }

int stats_rft1d_isf(const stats_rft1d_field *f, double alpha, double *u)
{
    if (!u || !(alpha > 0 && alpha < 1) || !field_ok(f))
        return STATS_RFT1D_E_ARG;
    /* P[max > u] >= P[T > u], so the root is above the single-node quantile; P falls with u. */
    double lo = isinf(f->df) ? gsl_cdf_ugaussian_Qinv(alpha) : gsl_cdf_tdist_Qinv(alpha, f->df), hi, p;
    if (!isfinite(lo))
        return STATS_RFT1D_E_NOCONV;
    hi = fmax(2 * fabs(lo), 1);
    int s;
    while ((s = stats_rft1d_sf(f, hi, &p)) == STATS_RFT1D_OK && p > alpha && hi < 1e6)
        hi *= 2;
    if (s)
        return s;
    if (p > alpha)
        return STATS_RFT1D_E_NOCONV;
    for (int it = 0; it < STATS_RFT1D_ISF_STEPS && hi - lo > 1e-13 * fmax(1, fabs(hi)); it++) {
        double mid = 0.5 * (lo + hi);
        if ((s = stats_rft1d_sf(f, mid, &p)))
            return s;
        if (p > alpha)
            lo = mid;
        else
            hi = mid;
    }
    *u = 0.5 * (lo + hi);
    return STATS_RFT1D_OK;
}

int stats_rft1d_fwhm(const double *r, size_t ncurves, size_t nodes, double *fwhm)
{
    if (!r || !fwhm || ncurves == 0 || nodes < 2)
        return STATS_RFT1D_E_ARG;
    double sum = 0;
    size_t used = 0;
    for (size_t q = 0; q < nodes; q++) {
        double ssq = 0, dsq = 0;
        for (size_t j = 0; j < ncurves; j++) {
            const double *c = r + j * nodes;
            double d = q == 0 ? c[1] - c[0] : q == nodes - 1 ? c[q] - c[q - 1] : 0.5 * (c[q + 1] - c[q - 1]);
            ssq += c[q] * c[q];
            dsq += d * d;
        }
        double v = dsq / (ssq + DBL_EPSILON);
        if (isnan(v))
            continue;
        sum += sqrt(v / STATS_RFT1D_FOUR_LN2);
        used++;
    }
    if (used == 0 || !(sum > 0) || !isfinite(sum))
        return STATS_RFT1D_E_ARG;
    *fwhm = (double)used / sum;
    return STATS_RFT1D_OK;
}

static int cmp_cluster(const void *a, const void *b)
{
    double x = ((const stats_rft1d_cluster *)a)->start, y = ((const stats_rft1d_cluster *)b)->start;
    return (x > y) - (x < y);
}

int stats_rft1d_clusters(const double *z, size_t nodes, double u, int two_tailed, stats_rft1d_cluster *out, size_t max,
                   size_t *nclusters)
{
    if (!z || !nclusters || (max && !out) || nodes < 1 || isnan(u))
        return STATS_RFT1D_E_ARG;
    size_t n = 0;
    for (int sign = 1; sign >= (two_tailed ? -1 : 1); sign -= 2) {
        size_t q = 0;
        while (q < nodes) {
            if (!(sign * z[q] >= u)) {
                q++;
                continue;
            }
            size_t a = q;
            while (q < nodes && sign * z[q] >= u)
                q++;
            size_t b = q - 1;
            double h = INFINITY;
            for (size_t i = a; i <= b; i++)
                h = fmin(h, sign * z[i]);
            double start = (double)a, end = (double)b;
            if (a > 0) {
                double z0 = sign * z[a - 1], z1 = sign * z[a];
                start = (double)a - (z1 - u) / (z1 - z0);
                h = fmin(h, u);
            }
            if (b < nodes - 1) {
                double z0 = sign * z[b], z1 = sign * z[b + 1];
                end = (double)b + (z0 - u) / (z0 - z1);
                h = fmin(h, u);
            }
            double extent = end - start;
            if (extent == 0)
                extent = 1;
            if (n < max)
                out[n] = (stats_rft1d_cluster){.start = start, .end = end, .extent = extent, .height = h, .sign = sign};
            n++;
        }
    }
    if (out && n > 1)
        qsort(out, n < max ? n : max, sizeof *out, cmp_cluster);
    *nclusters = n;
    return STATS_RFT1D_OK;
}
