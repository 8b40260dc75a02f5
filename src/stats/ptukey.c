/* ptukey.c - studentized range distribution function and quantile (MODEL.md section 9; the
 * integral representation of Copenhaver & Holland 1988, used by R's ptukey.c).
 *
 * For nmeans = k and w >= 0 the range of k standard normals has
 *     W(w) = P[range <= w] = k * Int phi(z) (Phi(z) - Phi(z - w))^(k-1) dz.
 * Shifting z by w/2 makes the bracket even, so
 *     W(w) = k * Int_0^inf (phi(y - w/2) + phi(y + w/2)) b(y)^(k-1) dy,
 *     b(y) = Phi(y + w/2) - Phi(y - w/2),
 * and the integrand is below 1e-18 beyond y = w/2 + 9.  With df = nu the statistic is the
 * range divided by s, nu s^2 ~ chi^2(nu):
 *     P[Q <= q] = Int f_nu(s) W(q s) ds.
 * Written in x = log s the density of s is proportional to exp(g(x)), g(x) = nu (x -
 * (exp(2x) - 1) / 2), which is smooth and log-concave for every nu > 0 (in s it is singular
 * at 0 for nu < 1) and has its mode at x = 0.  The outer integral is taken over the range
 * where g > -46 and divided by the integral of the density over the same range, so no
 * normalising constant (with its lgamma cancellation at large nu) is needed.
 */
#include "stats/ptukey.h"

#include <math.h>
#include <stddef.h>

#include <gsl/gsl_integration.h>

/* Gauss-Legendre points per panel and panel widths: chosen so that doubling either changes
 * no result by more than 1e-14 (checked by hand over nmeans 2..20, df 2..1e6). */
#define STATS_PTUKEY_GL_POINTS 16
#define STATS_PTUKEY_INNER_PANEL 1.25
#define STATS_PTUKEY_OUTER_PANELS 28
/* From STATS_PTUKEY_LARGE_DF on, the density of log s is close to a normal of SD 1/sqrt(2 df) and
 * W(q s) is smooth across its width, so fewer panels give the same integral (to 1e-14, by the
 * same doubling check, df 1e3..1e7): the Tukey quantiles of a model of 600,000 rows cost a
 * third as much. */
#define STATS_PTUKEY_LARGE_DF 1000.0
#define STATS_PTUKEY_LARGE_DF_PANELS 8
/* The outer range ends where the log density is this far below its mode (e^-46 = 1e-20). */
#define STATS_PTUKEY_OUTER_LOGCUT 46.0
/* The inner integrand is below 1e-18 beyond this distance from w/2. */
#define STATS_PTUKEY_INNER_TAIL 9.0
#define STATS_PTUKEY_MAXITER 200

static const char *const ptukey_messages[STATS_PTUKEY_STATUS_COUNT] = {
    [STATS_PTUKEY_OK] = "ok",
    [STATS_PTUKEY_E_DOMAIN] = "argument outside the domain of the studentized range distribution",
    [STATS_PTUKEY_E_NOMEM] = "out of memory",
    [STATS_PTUKEY_E_NOCONV] = "studentized range quantile search did not converge",
};

const char *stats_ptukey_strerror(int status)
{
    if (status < 0 || status >= STATS_PTUKEY_STATUS_COUNT || !ptukey_messages[status])
        return "unknown status";
    return ptukey_messages[status];
}

/* Upper normal tail, accurate far into the tail. */
static double norm_q(double x) { return 0.5 * erfc(x / M_SQRT2); }

static double norm_pdf(double x) { return exp(-0.5 * x * x) / sqrt(2.0 * M_PI); }

/* b^e by squaring: for the integer exponents k - 1 of every practical nmeans it costs a few
 * multiplications instead of a pow() call (a third of the time of a quantile), and differs
 * from pow() by a few units in the last place. */
static double ipow(double b, unsigned e)
{
    double r = 1.0;
    while (e) {
        if (e & 1u)
            r *= b;
        b *= b;
        e >>= 1;
    }
    return r;
}

/* P[range of k standard normals <= w]. */
static double range_cdf(double w, double k, const gsl_integration_glfixed_table *gl)
{
    const int int_k = k == floor(k) && k <= 1024.0;
    if (w <= 0.0)
        return 0.0;
    /* Bonferroni bound on the upper tail: every pair's difference exceeds w with probability
     * 2 Q(w / sqrt 2); once k(k-1) of those are negligible the cdf is 1 to double precision. */
    if (k * (k - 1.0) * norm_q(w / M_SQRT2) < 1e-19)
        return 1.0;
    const double h = 0.5 * w;
    const double end = h + STATS_PTUKEY_INNER_TAIL;
    const size_t panels = (size_t)ceil(end / STATS_PTUKEY_INNER_PANEL);
    const double width = end / (double)panels;
    double sum = 0.0;
    for (size_t j = 0; j < panels; j++) {
        const double a = width * (double)j, b = a + width;
        for (size_t i = 0; i < STATS_PTUKEY_GL_POINTS; i++) {
            double y, wt;
            gsl_integration_glfixed_point(a, b, i, &y, &wt, gl);
            double br;
            if (y >= h) /* both normal cdfs near 1: difference of upper tails */
                br = norm_q(y - h) - norm_q(y + h);
            else
                br = 1.0 - norm_q(y + h) - norm_q(h - y);
            if (br <= 0.0)
                continue;
            sum += wt * (norm_pdf(y - h) + norm_pdf(y + h)) * (int_k ? ipow(br, (unsigned)k - 1u) : pow(br, k - 1.0));
        }
    }
    double r = k * sum;
    return r > 1.0 ? 1.0 : r;
}

static double outer_logdens(double x, double nu) { return nu * (x - 0.5 * expm1(2.0 * x)); }

/* The x on the side given by dir (-1 or +1) where the log density falls to -LOGCUT. */
static double outer_limit(double nu, double dir)
{
    double inside = 0.0, outside = dir;
    while (outer_logdens(outside, nu) > -STATS_PTUKEY_OUTER_LOGCUT)
        outside *= 2.0;
    for (int it = 0; it < 200 && fabs(outside - inside) > 1e-12 * (1.0 + fabs(outside)); it++) {
        double mid = 0.5 * (inside + outside);
        if (outer_logdens(mid, nu) > -STATS_PTUKEY_OUTER_LOGCUT)
            inside = mid;
        else
            outside = mid;
    }
    return outside;
}

static int check_args(double nmeans, double df)
{
    if (!(nmeans >= 2.0) || !isfinite(nmeans) || !(df > 0.0))
        return STATS_PTUKEY_E_DOMAIN;
    return STATS_PTUKEY_OK;
}

int stats_ptukey_cdf(double q, double nmeans, double df, double *p)
{
    if (!p || isnan(q))
        return STATS_PTUKEY_E_DOMAIN;
    int rc = check_args(nmeans, df);
    if (rc)
        return rc;
    if (q <= 0.0) {
        *p = 0.0;
        return STATS_PTUKEY_OK;
    }
    if (isinf(q)) {
        *p = 1.0;
        return STATS_PTUKEY_OK;
    }
    gsl_integration_glfixed_table *gl = gsl_integration_glfixed_table_alloc(STATS_PTUKEY_GL_POINTS);
    if (!gl)
        return STATS_PTUKEY_E_NOMEM;
    double r;
    if (isinf(df)) {
        r = range_cdf(q, nmeans, gl);
    } else {
        const double lo = outer_limit(df, -1.0), hi = outer_limit(df, 1.0);
        const size_t panels = df >= STATS_PTUKEY_LARGE_DF ? STATS_PTUKEY_LARGE_DF_PANELS : STATS_PTUKEY_OUTER_PANELS;
        const double width = (hi - lo) / (double)panels;
        double num = 0.0, den = 0.0;
        for (size_t j = 0; j < panels; j++) {
            const double a = lo + width * (double)j, b = a + width;
            for (size_t i = 0; i < STATS_PTUKEY_GL_POINTS; i++) {
                double x, wt;
                gsl_integration_glfixed_point(a, b, i, &x, &wt, gl);
                const double f = wt * exp(outer_logdens(x, df));
                den += f;
                if (f > 0.0)
                    num += f * range_cdf(q * exp(x), nmeans, gl);
            }
        }
        r = num / den;
    }
    gsl_integration_glfixed_table_free(gl);
    *p = r < 0.0 ? 0.0 : (r > 1.0 ? 1.0 : r);
    return STATS_PTUKEY_OK;
}

int stats_ptukey_upper(double q, double nmeans, double df, double *p)
{
    if (!p)
        return STATS_PTUKEY_E_DOMAIN;
    double c;
    int rc = stats_ptukey_cdf(q, nmeans, df, &c);
    if (rc)
        return rc;
    *p = 1.0 - c;
    return STATS_PTUKEY_OK;
}

int stats_ptukey_quantile(double prob, double nmeans, double df, double *q)
{
    if (!q || !(prob >= 0.0) || !(prob < 1.0))
        return STATS_PTUKEY_E_DOMAIN;
    int rc = check_args(nmeans, df);
    if (rc)
        return rc;
    if (prob == 0.0) {
        *q = 0.0;
        return STATS_PTUKEY_OK;
    }
    /* Bracket [a, b] with F(a) < prob <= F(b), then the Illinois variant of regula falsi,
     * which keeps the bracket and converges superlinearly on this smooth monotone cdf. */
    double a = 0.0, fa = -prob, b = 1.0, fb;
    for (int it = 0;; it++) {
        double c;
        if ((rc = stats_ptukey_cdf(b, nmeans, df, &c)))
            return rc;
        fb = c - prob;
        if (fb >= 0.0)
            break;
        a = b;
        fa = fb;
        b *= 2.0;
        if (it > 60)
            return STATS_PTUKEY_E_NOCONV;
    }
    int side = 0;
    for (int it = 0; it < STATS_PTUKEY_MAXITER; it++) {
        double c = (a * fb - b * fa) / (fb - fa);
        if (!(c > a && c < b))
            c = 0.5 * (a + b);
        double fc;
        if ((rc = stats_ptukey_cdf(c, nmeans, df, &fc)))
            return rc;
        fc -= prob;
        if (fc == 0.0 || (b - a) < 1e-13 * b) {
            *q = c;
            return STATS_PTUKEY_OK;
        }
        if (fc > 0.0) {
            b = c;
            fb = fc;
            if (side == 1)
                fa *= 0.5;
            side = 1;
        } else {
            a = c;
            fa = fc;
            if (side == -1)
                fb *= 0.5;
            side = -1;
        }
        if (fabs(fc) < 1e-15 && (b - a) < 1e-10 * b) {
            *q = c;
            return STATS_PTUKEY_OK;
        }
    }
    return STATS_PTUKEY_E_NOCONV;
}
