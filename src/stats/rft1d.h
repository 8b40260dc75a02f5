/* rft1d.h - random field theory for one-dimensional statistic fields (curves over the pitch
 * cycle): the expected Euler characteristic of an excursion set, the family-wise threshold,
 * cluster-level p values and the smoothness (FWHM) of a set of residual curves.
 *
 * The formulas are those of Friston et al. 1994 (Hum Brain Mapp 1:210, cluster extent),
 * Worsley et al. 1996 (Hum Brain Mapp 4:58, Euler characteristic densities) and Kiebel et
 * al. 1999 (NeuroImage 10:756, FWHM from residuals) in the 1-D form spm1d's rft1d module
 * evaluates (Pataky 2016, J Biomech 49:1468; spm1d/rft1d/prob.py and geom.py):
 *
 *   search region: Q nodes one unit apart, resel counts R0 = 1, R1 = (Q - 1) / FWHM
 *   EC densities (t field, v df):  rho0(u) = P[T_v > u],
 *                                  rho1(u) = sqrt(4 ln 2) / (2 pi) (1 + u^2 / v)^(-(v - 1) / 2)
 *                 (Gaussian field, v = INFINITY: rho0 = P[Z > u], rho1 = sqrt(4 ln 2)/(2 pi) e^(-u^2/2))
 *   each density at least DBL_EPSILON (spm12's floor);  E[EC] = R0 rho0 + R1 rho1
 *   field maximum: P[max > u] = 1 - exp(-(E[EC] + eps)), optionally replaced by the
 *                 Bonferroni bound Q P[T > u] when that is smaller, and never below the
 *                 single-node P[T > u]
 *   cluster of extent k resels whose lowest height is h: Ek = rho0(h) / rho1(h),
 *                 beta = (Gamma(3/2) / Ek)^2, P = 1 - exp(-(E[EC](h) + eps) exp(-beta k^2))
 *   FWHM: with residual curves r_j (J curves, Q nodes), the central-difference derivative
 *                 d_j (one-sided at the ends), per node v = sum_j d_j^2 / (sum_j r_j^2 + eps),
 *                 resels per node sqrt(v / (4 ln 2)), FWHM = 1 / mean over nodes of that
 *                 (nodes where every residual is zero are left out).
 *
 * All probabilities are one-tailed; a two-tailed test uses alpha / 2 for the threshold and
 * doubles cluster p values (capped at 1), as spm1d does.  A leaf module: no state, no I/O.
 */
#ifndef PITCHLAB_RFT1D_H
#define PITCHLAB_RFT1D_H

#include <stddef.h>

typedef enum stats_rft1d_status {
    STATS_RFT1D_OK = 0,
    STATS_RFT1D_E_ARG,      /* df <= 0 or NaN, fewer than 2 nodes, FWHM <= 0, alpha outside (0, 1), NULL */
    STATS_RFT1D_E_NOCONV,   /* the threshold search found no bracket */
    STATS_RFT1D_STATUS_COUNT
} stats_rft1d_status;

/* Message for a status code; never NULL. */
const char *stats_rft1d_strerror(int status);

/* The search region and field type: Q nodes, smoothness in node units, t field with df
 * (INFINITY for a Gaussian field), Bonferroni replacement of the field-maximum probability. */
typedef struct stats_rft1d_field {
    size_t nodes;
    double fwhm;
    double df;
    int bonferroni;
} stats_rft1d_field;

/* The EC densities rho0, rho1 at height u (before the DBL_EPSILON floor). */
int stats_rft1d_ec_density(double u, double df, double rho[2]) __attribute__((warn_unused_result));

/* Expected Euler characteristic of the excursion set above u (spm1d's "expected number of
 * upcrossings") into *ec. */
int stats_rft1d_expected_ec(const stats_rft1d_field *f, double u, double *ec) __attribute__((warn_unused_result));

/* P[max of the field > u] into *p. */
int stats_rft1d_sf(const stats_rft1d_field *f, double u, double *p) __attribute__((warn_unused_result));

/* The height u with P[max > u] = alpha (one-tailed) into *u, to about 1e-12 relative. */
int stats_rft1d_isf(const stats_rft1d_field *f, double alpha, double *u) __attribute__((warn_unused_result));

/* Cluster-level p (one-tailed) of a supra-threshold cluster of extent k_resels (extent in
 * nodes / FWHM) whose lowest height is h.  k_resels = 0 gives the field-maximum p at h. */
int stats_rft1d_p_cluster(const stats_rft1d_field *f, double k_resels, double h, double *p) __attribute__((warn_unused_result));

/* Smoothness of ncurves residual curves of nodes values each (row-major, curve by curve)
 * into *fwhm.  STATS_RFT1D_E_ARG when fewer than 2 nodes, no curve, or every node has zero
 * variance or zero gradient (an infinitely smooth or empty field). */
int stats_rft1d_fwhm(const double *r, size_t ncurves, size_t nodes, double *fwhm) __attribute__((warn_unused_result));

/* One supra-threshold cluster of a statistic curve z (nodes values) above u (sign +1) or
 * below -u (sign -1).  start/end are node positions interpolated linearly to where the curve
 * crosses the threshold (a cluster touching an end of the curve starts or ends there);
 * extent = end - start in node units (1 when a cluster is a single node that touches no
 * crossing); height = the lowest |z| in the cluster, u when it is interpolated. */
typedef struct stats_rft1d_cluster {
    double start, end, extent, height;
    int sign;
} stats_rft1d_cluster;

/* The clusters of z above u and, when two_tailed, below -u, ordered by start; at most
 * max clusters are written to out, *nclusters is the total found. */
int stats_rft1d_clusters(const double *z, size_t nodes, double u, int two_tailed, stats_rft1d_cluster *out, size_t max,
                   size_t *nclusters) __attribute__((warn_unused_result));

#endif
