/* ptukey.h - the studentized range distribution (Tukey's HSD), as R's ptukey/qtukey
 * (MODEL.md section 9: Tukey-adjusted pairwise pitch-type comparisons, emmeans adjust = "tukey").
 *
 * Q = (max - min of nmeans iid N(0, 1)) / s with df * s^2 ~ chi^2(df) independent of them.
 * The distribution function is the two-level integral of Copenhaver & Holland (1988), which
 * R's ptukey.c evaluates: an inner integral for the range of normals (infinite df) and an
 * outer integral over the distribution of s.  This module evaluates both integrals with
 * composite Gauss-Legendre rules on ranges chosen from the integrands' tails, so the result
 * is accurate to about 1e-12 absolute (R's own routine is accurate to about 1e-9).  Only
 * R's default nranges = 1 is provided.  No state: every function is reentrant.
 */
#ifndef PITCHLAB_PTUKEY_H
#define PITCHLAB_PTUKEY_H

typedef enum stats_ptukey_status {
    STATS_PTUKEY_OK = 0,
    STATS_PTUKEY_E_DOMAIN,  /* nmeans < 2, df <= 0 or NaN, probability outside [0, 1], NULL output */
    STATS_PTUKEY_E_NOMEM,   /* the quadrature table could not be allocated */
    STATS_PTUKEY_E_NOCONV,  /* the quantile search did not converge */
    STATS_PTUKEY_STATUS_COUNT
} stats_ptukey_status;

/* Message for a status code; never NULL ("unknown status" for codes out of range). */
const char *stats_ptukey_strerror(int status);

/* P[Q <= q] for nmeans means and df degrees of freedom into *p.  df may be INFINITY (the
 * range of standard normals).  q <= 0 gives 0, q = +INFINITY gives 1.  nmeans need not be an
 * integer (as in R).  Returns STATS_PTUKEY_OK or STATS_PTUKEY_E_DOMAIN / STATS_PTUKEY_E_NOMEM, leaving *p unset. */
int stats_ptukey_cdf(double q, double nmeans, double df, double *p) __attribute__((warn_unused_result));

/* P[Q > q] = 1 - stats_ptukey_cdf, R's ptukey(q, nmeans, df, lower.tail = FALSE).  Computed as a
 * difference from 1 (like R), so its relative accuracy is limited below about 1e-12. */
int stats_ptukey_upper(double q, double nmeans, double df, double *p) __attribute__((warn_unused_result));

/* The quantile: the q with P[Q <= q] = prob, 0 <= prob < 1, into *q, found by a bracketing
 * secant search to 1e-12 relative (R's qtukey stops at 1e-4 between iterates, so the two
 * agree to about 1e-8).  prob = 0 gives 0.  Returns STATS_PTUKEY_OK, STATS_PTUKEY_E_DOMAIN,
 * STATS_PTUKEY_E_NOMEM or STATS_PTUKEY_E_NOCONV. */
int stats_ptukey_quantile(double prob, double nmeans, double df, double *q) __attribute__((warn_unused_result));

#endif
