/* deriv.h - first and second time derivatives of uniformly sampled signals.
 *
 * Implements MODEL.md section 6 ("angular velocity and acceleration of each coordinate by
 * central differences on the filtered angles (the dissertation's Eq. 89/91) or by
 * differentiating a smoothing spline").  Both methods are NaN-aware: a non-finite sample
 * is invalid, invalid samples split the signal into runs, each run is differentiated on
 * its own, and every output at an invalid sample is NaN.
 *
 * Central differences (kin_deriv_central), h the sample interval:
 *   interior   d1[i] = (x[i+1] - x[i-1]) / (2h)                  (Eq. 89)
 *              d2[i] = (x[i+1] - 2 x[i] + x[i-1]) / h^2           (Eq. 91)
 *   run ends   KIN_DERIV_END_ONE_SIDED (default): second-order one-sided formulas, exact
 *              for quadratics like the interior ones:
 *              d1[0] = (-3 x0 + 4 x1 - x2) / (2h), mirrored at the last sample;
 *              d2[0] = (2 x0 - 5 x1 + 4 x2 - x3) / h^2 (exact for cubics), mirrored.
 *              A run of 3 samples takes d2 = (x0 - 2 x1 + x2) / h^2 at all three; a run of
 *              2 takes d1 = (x1 - x0) / h at both and d2 NaN; a run of 1 gives NaN.
 *              KIN_DERIV_END_NAN: the first and last sample of each run get NaN (only the
 *              Eq. 89/91 values are reported).
 *
 * Smoothing spline (kin_deriv_smoothing_spline): the cubic smoothing spline of Reinsch,
 * the function s minimising  sum_i (x_i - s(t_i))^2 + lambda * integral s''(t)^2 dt  over a
 * run (natural end conditions, knots at the samples), computed in the Green & Silverman
 * form (R + lambda Q^T Q) gamma = Q^T x, s = x - lambda Q gamma, with gamma the knot second
 * derivatives, solved by a banded LDL^T factorisation (O(n)).  Derivatives are those of
 * the piecewise cubic at the knots: d2[i] = gamma_i and d1 from the cubic of the interval.
 * lambda = 0 gives the interpolating natural spline; lambda -> infinity the least-squares
 * line.  lambda is in s^3 when t is in s; kin_deriv_spline_lambda() maps a cutoff
 * frequency to it.  A run of 2 samples gives the line through them; a run of 1 gives NaN.
 */
#ifndef PITCHLAB_KIN_DERIV_H
#define PITCHLAB_KIN_DERIV_H
#include <stddef.h>

typedef enum {
    KIN_DERIV_OK = 0,
    KIN_DERIV_EINVAL,  /* NULL pointer, or n = 0 */
    KIN_DERIV_ESTEP,   /* sample interval not positive and finite */
    KIN_DERIV_EEND,    /* unknown end rule */
    KIN_DERIV_ELAMBDA, /* smoothing parameter negative or not finite */
    KIN_DERIV_ESIZE,   /* more samples than the workspace was allocated for */
    KIN_DERIV_ENOMEM,  /* allocation failed or the size would overflow */
    KIN_DERIV_ECOUNT   /* number of codes; not an error */
} kin_deriv_status;

typedef enum {
    KIN_DERIV_END_ONE_SIDED = 0,
    KIN_DERIV_END_NAN = 1
} kin_deriv_end_rule;

typedef struct kin_deriv_ws kin_deriv_ws;

/* Message for a status code; never NULL. */
const char *kin_deriv_strerror(int status);

/* Central differences of x[0..n-1] with sample interval h into d1 and/or d2 (either may be
 * NULL, not both; each n doubles owned by the caller, not aliasing x). */
int kin_deriv_central(const double *x, size_t n, double h, kin_deriv_end_rule end,
                      double *d1, double *d2) __attribute__((warn_unused_result));

/* Workspace for smoothing splines of up to n_max samples; *out owns it (free with
 * kin_deriv_ws_free), NULL on failure.  Not to be shared between threads. */
int kin_deriv_ws_alloc(kin_deriv_ws **out, size_t n_max) __attribute__((warn_unused_result));

/* Frees the workspace; NULL is allowed. */
void kin_deriv_ws_free(kin_deriv_ws *ws);

/* Smoothing spline of x[0..n-1] (n <= the workspace's n_max) with interval h and
 * smoothing parameter lambda: the smoothed values into s, the first and second derivatives
 * into d1 and d2 (each may be NULL; n doubles owned by the caller, not aliasing x). */
int kin_deriv_smoothing_spline(kin_deriv_ws *ws, const double *x, size_t n, double h,
                               double lambda, double *s, double *d1, double *d2)
    __attribute__((warn_unused_result));

/* The lambda at which the smoothing spline of a long uniformly sampled run passes half the
 * amplitude (-6 dB) of a sinusoid at cutoff_hz: the spline acts in the interior as the
 * filter 1 / (1 + lambda h omega^4), so lambda = 1 / (h (2 pi cutoff)^4), h = 1 / rate.
 * This is the continuous-time limit; sampled at rate >> cutoff it holds to about 1 %.
 * Returns 0 on success; KIN_DERIV_ESTEP or KIN_DERIV_ELAMBDA for a bad rate or cutoff. */
int kin_deriv_spline_lambda(double cutoff_hz, double rate_hz, double *lambda)
    __attribute__((warn_unused_result));

#endif
