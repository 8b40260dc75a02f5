/* ddf.c - Satterthwaite, Kenward-Roger and containment denominator df, Wald t and F tests
 * and Type III ANOVA for a fitted linear mixed model (MODEL.md section 9; the methods of
 * lmerTest 3.1, pbkrtest 0.5 and SAS PROC MIXED DDFM=CONTAIN as described in ddf.h).
 *
 * Dense linear algebra on small matrices (p x p, parameters x parameters, one block of
 * random-effect columns) is written out here rather than taken from GSL, because GSL's
 * factorisations report a non-positive-definite matrix through the process-wide error
 * handler, while this module must return a status instead.
 */
#include "stats/ddf.h"
#include "stats/eigen.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_gamma.h>

static const char *const ddf_messages[STATS_DDF_STATUS_COUNT] = {
    [STATS_DDF_OK] = "ok",
    [STATS_DDF_E_ARG] = "invalid argument (NULL, empty, out of range or non-finite)",
    [STATS_DDF_E_NOMEM] = "out of memory",
    [STATS_DDF_E_CALLBACK] = "the deviance or vcov callback failed",
    [STATS_DDF_E_NOTREML] = "Kenward-Roger's method is only available for REML model fits",
    [STATS_DDF_E_TOO_LARGE] = "unsupported: problem too large for the dense computation",
    [STATS_DDF_E_SINGULAR] = "matrix not positive definite (contrast without variance or singular covariance)",
    [STATS_DDF_E_NUMERIC] = "non-finite value in a derivative or statistic",
};

const char *stats_ddf_strerror(int status)
{
    if (status < 0 || status >= STATS_DDF_STATUS_COUNT || !ddf_messages[status])
        return "unknown status";
    return ddf_messages[status];
}

/* ---- distribution tails ------------------------------------------------------------- */

/* Continued fraction of the incomplete beta function (modified Lentz); converges quickly
 * for x < (a + 1) / (a + b + 2). */
static double betacf(double a, double b, double x)
{
    const double tiny = 1e-300;
    double qab = a + b, qap = a + 1.0, qam = a - 1.0;
    double c = 1.0, d = 1.0 - qab * x / qap;
    if (fabs(d) < tiny)
        d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= 100000; m++) {
        double m2 = 2.0 * m;
        double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if (fabs(d) < tiny)
            d = tiny;
        c = 1.0 + aa / c;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        h *= d * c;
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if (fabs(d) < tiny)
            d = tiny;
        c = 1.0 + aa / c;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < 1e-16)
            break;
    }
    return h;
}

/* log of the regularised incomplete beta I_x(a, b), given x and y = 1 - x separately so
 * that neither loses digits to the subtraction. */
static double log_ibeta(double a, double b, double x, double y)
{
    if (x <= 0.0)
        return -INFINITY;
    if (y <= 0.0)
        return 0.0;
    double lbeta = gsl_sf_lnbeta(a, b); /* accurate when a >> b, unlike lgamma differences */
    if (x < (a + 1.0) / (a + b + 2.0))
        return a * log(x) + b * log(y) - lbeta - log(a) + log(betacf(a, b, x));
    double lc = b * log(y) + a * log(x) - lbeta - log(b) + log(betacf(b, a, y));
    return log1p(-exp(lc));
}

double stats_ddf_pvalue_t(double t, double df)
{
    if (isnan(t) || !(df > 0.0))
        return NAN;
    double at = fabs(t);
    if (isinf(df))
        return erfc(at / M_SQRT2);
    if (isinf(at))
        return 0.0;
    double t2 = at * at;
    return exp(log_ibeta(0.5 * df, 0.5, df / (df + t2), t2 / (df + t2)));
}

double stats_ddf_pvalue_f(double f, double df1, double df2)
{
    if (isnan(f) || !(df1 > 0.0) || isinf(df1) || !(df2 > 0.0))
        return NAN;
    if (f <= 0.0)
        return 1.0;
    if (isinf(f))
        return 0.0;
    if (isinf(df2))
        return gsl_sf_gamma_inc_Q(0.5 * df1, 0.5 * df1 * f);
    double den = df2 + df1 * f;
    return exp(log_ibeta(0.5 * df2, 0.5 * df1, df2 / den, df1 * f / den));
}

static double t_cdf(double x, double df)
{
    double p2 = stats_ddf_pvalue_t(x, df);
    return x > 0.0 ? 1.0 - 0.5 * p2 : 0.5 * p2;
}

double stats_ddf_qt(double prob, double df)
{
    if (!(prob > 0.0) || !(prob < 1.0) || !(df > 0.0))
        return NAN;
    if (isinf(df))
        return gsl_cdf_ugaussian_Pinv(prob);
    /* GSL's starting value, then Newton steps on the accurate cdf above. */
    double x = gsl_cdf_tdist_Pinv(prob, df);
    double lc = lgamma(0.5 * (df + 1.0)) - lgamma(0.5 * df) - 0.5 * log(df * M_PI);
    for (int it = 0; it < 8 && isfinite(x); it++) {
        double dens = exp(lc - 0.5 * (df + 1.0) * log1p(x * x / df));
        if (!(dens > 0.0))
            break;
        double step = (t_cdf(x, df) - prob) / dens;
        x -= step;
        if (fabs(step) <= 1e-15 * (1.0 + fabs(x)))
            break;
    }
    return x;
}

/* ---- small dense linear algebra ----------------------------------------------------- */

/* In-place Cholesky a = L L' (lower triangle of row-major a); 0 ok, -1 not pos. def. */
static int chol(size_t n, double *a)
{
    for (size_t j = 0; j < n; j++) {
        double s = a[j * n + j];
        for (size_t k = 0; k < j; k++)
            s -= a[j * n + k] * a[j * n + k];
        if (!(s > 0.0) || !isfinite(s))
            return -1;
        double d = sqrt(s);
        a[j * n + j] = d;
        for (size_t i = j + 1; i < n; i++) {
            double t = a[i * n + j];
            for (size_t k = 0; k < j; k++)
                t -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = t / d;
        }
        for (size_t i = 0; i < j; i++)
            a[i * n + j] = 0.0;
    }
    return 0;
}

/* Solves (L L') X = B in place, B n x m row-major. */
static void chol_solve(size_t n, const double *l, double *b, size_t m)
{
    for (size_t c = 0; c < m; c++) {
        for (size_t i = 0; i < n; i++) {
            double s = b[i * m + c];
            for (size_t k = 0; k < i; k++)
                s -= l[i * n + k] * b[k * m + c];
            b[i * m + c] = s / l[i * n + i];
        }
        for (size_t i = n; i-- > 0;) {
            double s = b[i * m + c];
            for (size_t k = i + 1; k < n; k++)
                s -= l[k * n + i] * b[k * m + c];
            b[i * m + c] = s / l[i * n + i];
        }
    }
}

/* Symmetric eigen-decomposition (stats/eigen): a (n x n, destroyed) into eigenvalues w
 * (descending, like R's eigen) and eigenvectors in the columns of v. */
static void sym_eigen(size_t n, double *a, double *w, double *v)
{
    stats_eigen_jacobi(n, a, w, v, DBL_EPSILON * DBL_EPSILON * 1e-4);
    stats_eigen_sort_desc(n, w, v);
}

/* x' A y for A n x n. */
static double qform2(size_t n, const double *x, const double *a, const double *y)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
        double r = 0.0;
        for (size_t j = 0; j < n; j++)
            r += a[i * n + j] * y[j];
        s += x[i] * r;
    }
    return s;
}

/* C = A B with A m x k, B k x n (all row-major). */
static void matmul(size_t m, size_t k, size_t n, const double *a, const double *b, double *c)
{
    memset(c, 0, m * n * sizeof *c);
    for (size_t i = 0; i < m; i++)
        for (size_t l = 0; l < k; l++) {
            double t = a[i * k + l];
            if (t == 0.0)
                continue;
            for (size_t j = 0; j < n; j++)
                c[i * n + j] += t * b[l * n + j];
        }
}

/* C += alpha A' B with A m x k, B m x n: C is k x n. */
static void matmul_tn_acc(size_t m, size_t k, size_t n, double alpha, const double *a, const double *b,
                          double *c)
{
    for (size_t r = 0; r < m; r++)
        for (size_t i = 0; i < k; i++) {
            double t = alpha * a[r * k + i];
            if (t == 0.0)
                continue;
            for (size_t j = 0; j < n; j++)
                c[i * n + j] += t * b[r * n + j];
        }
}

static double trace_prod(size_t n, const double *a, const double *b) /* tr(A B) */
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++)
            s += a[i * n + j] * b[j * n + i];
    return s;
}

static int all_finite(size_t n, const double *a)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return 0;
    return 1;
}

/* sum_sq / mean_sq / p of an F row in lmerTest's layout. */
static void fill_ftest(stats_ddf_ftest *out, double f, double ndf, double ddf, double sigma2, double scaling)
{
    out->f_value = f;
    out->num_df = ndf;
    out->den_df = ddf;
    out->mean_sq = f * sigma2;
    out->sum_sq = f * sigma2 * ndf;
    out->p_value = stats_ddf_pvalue_f(f, ndf, ddf);
    out->f_scaling = scaling;
}

static void fill_ttest(stats_ddf_ttest *out, double est, double var, double df)
{
    out->estimate = est;
    out->se = sqrt(var);
    out->df = df;
    out->t = est / out->se;
    out->p = stats_ddf_pvalue_t(out->t, df);
}

static double dot(size_t n, const double *a, const double *b)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* ---- Satterthwaite ------------------------------------------------------------------ */

struct stats_ddf_satt {
    size_t p, nvp;
    double sigma2;
    double *beta;  /* p */
    double *vcov;  /* p x p */
    double *hess;  /* nvp x nvp */
    double *a;     /* nvp x nvp: 2 H^+ */
    double *jac;   /* nvp blocks of p x p */
    size_t nneg, nzero;
};

/* numDeriv's defaults for method "Richardson", which lmerTest uses: hessian() passes
 * d = 0.1 to genD, jacobian() keeps d = 1e-4; both use eps = 1e-4 for x near 0. */
#define ND_D_HESSIAN 0.1
#define ND_D_JACOBIAN 1e-4
#define ND_EPS 1e-4
#define ND_R 4
/* Hessian eigenvalue threshold of lmerTest's as_lmerModLT. */
#define SATT_EIG_TOL 1e-8

static double nd_zero_tol(void) { return sqrt(DBL_EPSILON / 7e-7); }

static void richardson(double *d, size_t stride, size_t len)
{
    /* d[k * stride + j], k = 0..ND_R-1, j = 0..len-1; the result ends in row 0. */
    for (int m = 1; m < ND_R; m++) {
        double f = pow(4.0, m);
        for (int k = 0; k < ND_R - m; k++)
            for (size_t j = 0; j < len; j++)
                d[k * stride + j] = (d[(k + 1) * stride + j] * f - d[k * stride + j]) / (f - 1.0);
    }
}

static int satt_hessian(const stats_ddf_model *m, double *x, const double *h0, double *hess)
{
    const size_t n = m->nvarpar;
    double f0, f1, f2;
    double hd[ND_R], dd[ND_R];
    double *hdiag = hess; /* diagonal first, kept in place */
    if (m->devfun_vp(m->ctx, m->varpar, &f0))
        return STATS_DDF_E_CALLBACK;
    for (size_t i = 0; i < n; i++) {
        double h = h0[i];
        for (int k = 0; k < ND_R; k++) {
            memcpy(x, m->varpar, n * sizeof *x);
            x[i] = m->varpar[i] + h;
            if (m->devfun_vp(m->ctx, x, &f1))
                return STATS_DDF_E_CALLBACK;
            x[i] = m->varpar[i] - h;
            if (m->devfun_vp(m->ctx, x, &f2))
                return STATS_DDF_E_CALLBACK;
            hd[k] = (f1 - 2.0 * f0 + f2) / (h * h);
            h /= 2.0;
        }
        richardson(hd, 1, 1);
        hdiag[i * n + i] = hd[0];
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < i; j++) {
            double hi = h0[i], hj = h0[j];
            for (int k = 0; k < ND_R; k++) {
                memcpy(x, m->varpar, n * sizeof *x);
                x[i] += hi;
                x[j] += hj;
                if (m->devfun_vp(m->ctx, x, &f1))
                    return STATS_DDF_E_CALLBACK;
                memcpy(x, m->varpar, n * sizeof *x);
                x[i] -= hi;
                x[j] -= hj;
                if (m->devfun_vp(m->ctx, x, &f2))
                    return STATS_DDF_E_CALLBACK;
                dd[k] = (f1 - 2.0 * f0 + f2 - hdiag[i * n + i] * hi * hi - hdiag[j * n + j] * hj * hj) /
                        (2.0 * hi * hj);
                hi /= 2.0;
                hj /= 2.0;
            }
            richardson(dd, 1, 1);
            hess[i * n + j] = hess[j * n + i] = dd[0];
        }
    return all_finite(n * n, hess) ? STATS_DDF_OK : STATS_DDF_E_NUMERIC;
}

static int satt_jacobian(const stats_ddf_model *m, double *x, const double *h0, double *jac, double *work)
{
    const size_t n = m->nvarpar, pp = m->p * m->p;
    double *f1 = work, *f2 = work + pp, *a = work + 2 * pp; /* a: ND_R x pp */
    for (size_t i = 0; i < n; i++) {
        double h = h0[i];
        for (int k = 0; k < ND_R; k++) {
            memcpy(x, m->varpar, n * sizeof *x);
            x[i] = m->varpar[i] + h;
            if (m->vcov_vp(m->ctx, x, f1))
                return STATS_DDF_E_CALLBACK;
            x[i] = m->varpar[i] - h;
            if (m->vcov_vp(m->ctx, x, f2))
                return STATS_DDF_E_CALLBACK;
            for (size_t j = 0; j < pp; j++)
                a[k * pp + j] = (f1[j] - f2[j]) / (2.0 * h);
            h /= 2.0;
        }
        richardson(a, pp, pp);
        memcpy(jac + i * pp, a, pp * sizeof *a);
    }
    return all_finite(n * pp, jac) ? STATS_DDF_OK : STATS_DDF_E_NUMERIC;
}

void stats_ddf_satt_free(stats_ddf_satt *s)
{
    if (!s)
        return;
    free(s->beta);
    free(s->vcov);
    free(s->hess);
    free(s->a);
    free(s->jac);
    free(s);
}

int stats_ddf_satt_alloc(const stats_ddf_model *m, stats_ddf_satt **out)
{
    if (!m || !out || m->p == 0 || m->nvarpar == 0 || !m->beta || !m->vcov || !m->varpar || !m->devfun_vp ||
        !m->vcov_vp || !(m->sigma2 > 0.0) || !isfinite(m->sigma2) || !all_finite(m->nvarpar, m->varpar))
        return STATS_DDF_E_ARG;
    *out = NULL;
    const size_t p = m->p, n = m->nvarpar, pp = p * p;
    stats_ddf_satt *s = calloc(1, sizeof *s);
    double *x = malloc(n * sizeof *x), *h0 = malloc(n * sizeof *h0);
    double *work = malloc((2 + ND_R) * pp * sizeof *work);
    double *ev = malloc(n * sizeof *ev), *evec = malloc(n * n * sizeof *evec), *tmp = malloc(n * n * sizeof *tmp);
    int rc = STATS_DDF_E_NOMEM;
    if (!s || !x || !h0 || !work || !ev || !evec || !tmp)
        goto done;
    s->p = p;
    s->nvp = n;
    s->sigma2 = m->sigma2;
    s->beta = malloc(p * sizeof *s->beta);
    s->vcov = malloc(pp * sizeof *s->vcov);
    s->hess = calloc(n * n, sizeof *s->hess);
    s->a = calloc(n * n, sizeof *s->a);
    s->jac = malloc(n * pp * sizeof *s->jac);
    if (!s->beta || !s->vcov || !s->hess || !s->a || !s->jac)
        goto done;
    memcpy(s->beta, m->beta, p * sizeof *s->beta);
    memcpy(s->vcov, m->vcov, pp * sizeof *s->vcov);
    const double zt = nd_zero_tol();
    for (size_t i = 0; i < n; i++)
        h0[i] = fabs(ND_D_HESSIAN * m->varpar[i]) + ND_EPS * (fabs(m->varpar[i]) < zt);
    if ((rc = satt_hessian(m, x, h0, s->hess)))
        goto done;
    for (size_t i = 0; i < n; i++)
        h0[i] = fabs(ND_D_JACOBIAN * m->varpar[i]) + ND_EPS * (fabs(m->varpar[i]) < zt);
    if ((rc = satt_jacobian(m, x, h0, s->jac, work)))
        goto done;
    /* A = 2 H^+ over the eigenvalues above the tolerance (lmerTest's Moore-Penrose step);
     * at a boundary fit a zero or negative curvature is dropped instead of inverted. */
    memcpy(tmp, s->hess, n * n * sizeof *tmp);
    sym_eigen(n, tmp, ev, evec);
    for (size_t k = 0; k < n; k++) {
        if (ev[k] < -SATT_EIG_TOL)
            s->nneg++;
        if (ev[k] > -SATT_EIG_TOL && ev[k] < SATT_EIG_TOL)
            s->nzero++;
        if (!(ev[k] > SATT_EIG_TOL))
            continue;
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < n; j++)
                s->a[i * n + j] += 2.0 * evec[i * n + k] * evec[j * n + k] / ev[k];
    }
    rc = STATS_DDF_OK;
done:
    free(x);
    free(h0);
    free(work);
    free(ev);
    free(evec);
    free(tmp);
    if (rc) {
        stats_ddf_satt_free(s);
        return rc;
    }
    *out = s;
    return STATS_DDF_OK;
}

void stats_ddf_satt_hessian_notes(const stats_ddf_satt *s, size_t *nnegative, size_t *nzero)
{
    if (nnegative)
        *nnegative = s ? s->nneg : 0;
    if (nzero)
        *nzero = s ? s->nzero : 0;
}

const double *stats_ddf_satt_vcov_varpar(const stats_ddf_satt *s) { return s ? s->a : NULL; }

/* Variance of l'beta and its Satterthwaite df; g: nvp scratch. */
static int satt_var_df(const stats_ddf_satt *s, const double *l, double *var, double *df, double *g)
{
    const size_t p = s->p, pp = p * p;
    double v = qform2(p, l, s->vcov, l);
    if (!(v > 0.0) || !isfinite(v))
        return STATS_DDF_E_SINGULAR;
    for (size_t i = 0; i < s->nvp; i++)
        g[i] = qform2(p, l, s->jac + i * pp, l);
    double den = qform2(s->nvp, g, s->a, g);
    *var = v;
    *df = den > 0.0 ? 2.0 * v * v / den : INFINITY;
    return isfinite(*df) || den <= 0.0 ? STATS_DDF_OK : STATS_DDF_E_NUMERIC;
}

int stats_ddf_satt_contrast(const stats_ddf_satt *s, const double *l, stats_ddf_ttest *out)
{
    if (!s || !l || !out || !all_finite(s->p, l))
        return STATS_DDF_E_ARG;
    double *g = malloc(s->nvp * sizeof *g);
    if (!g)
        return STATS_DDF_E_NOMEM;
    double var, df;
    int rc = satt_var_df(s, l, &var, &df, g);
    free(g);
    if (rc)
        return rc;
    fill_ttest(out, dot(s->p, l, s->beta), var, df);
    return STATS_DDF_OK;
}

int stats_ddf_satt_df(void *ctx, const double *l, double *df)
{
    if (!ctx || !df)
        return STATS_DDF_E_ARG;
    stats_ddf_ttest t;
    int rc = stats_ddf_satt_contrast((const stats_ddf_satt *)ctx, l, &t);
    if (rc)
        return rc;
    *df = t.df;
    return STATS_DDF_OK;
}

/* lmerTest's get_Fstat_ddf. */
static double fstat_ddf(const double *nu, size_t q)
{
    if (q == 1)
        return nu[0];
    int same = 1, small = 0;
    double mean = 0.0;
    for (size_t i = 0; i < q; i++) {
        if (i > 0 && fabs(nu[i] - nu[i - 1]) >= 1e-8)
            same = 0;
        if (nu[i] <= 2.0)
            small = 1;
        mean += nu[i] / (double)q;
    }
    if (same)
        return mean;
    if (small)
        return 2.0;
    double e = 0.0;
    for (size_t i = 0; i < q; i++)
        e += nu[i] / (nu[i] - 2.0);
    return 2.0 * e / (e - (double)q);
}

/* V = L C L' (q x q) for L q x p; scratch lc: q x p. */
static void lcl(size_t p, size_t q, const double *L, const double *c, double *lc, double *v)
{
    matmul(q, p, p, L, c, lc);
    for (size_t i = 0; i < q; i++)
        for (size_t j = 0; j < q; j++)
            v[i * q + j] = dot(p, lc + i * p, L + j * p);
}

int stats_ddf_satt_ftest(const stats_ddf_satt *s, const double *L, size_t q, stats_ddf_ftest *out)
{
    if (!s || !L || !out || q == 0 || !all_finite(q * s->p, L))
        return STATS_DDF_E_ARG;
    const size_t p = s->p;
    double *lc = malloc(q * p * sizeof *lc), *v = malloc(q * q * sizeof *v), *d = malloc(q * sizeof *d);
    double *pv = malloc(q * q * sizeof *pv), *ptl = malloc(q * p * sizeof *ptl), *nu = malloc(q * sizeof *nu);
    double *g = malloc(s->nvp * sizeof *g);
    int rc = STATS_DDF_E_NOMEM;
    if (!lc || !v || !d || !pv || !ptl || !nu || !g)
        goto done;
    lcl(p, q, L, s->vcov, lc, v);
    sym_eigen(q, v, d, pv);
    double tol = fmax(sqrt(DBL_EPSILON) * d[0], 0.0);
    size_t qr = 0;
    while (qr < q && d[qr] > tol)
        qr++;
    rc = STATS_DDF_E_SINGULAR;
    if (qr == 0)
        goto done;
    /* Rows of P'L along the positive-variance directions. */
    for (size_t mm = 0; mm < qr; mm++)
        for (size_t j = 0; j < p; j++) {
            double t = 0.0;
            for (size_t i = 0; i < q; i++)
                t += pv[i * q + mm] * L[i * p + j];
            ptl[mm * p + j] = t;
        }
    double fsum = 0.0;
    for (size_t mm = 0; mm < qr; mm++) {
        double var;
        if ((rc = satt_var_df(s, ptl + mm * p, &var, &nu[mm], g)))
            goto done;
        double est = dot(p, ptl + mm * p, s->beta);
        /* lmerTest divides by the eigenvalue in the multi-df case and by the recomputed
         * variance in the one-df case; the two agree to rounding. */
        fsum += est * est / (qr == 1 ? var : d[mm]);
    }
    fill_ftest(out, fsum / (double)qr, (double)qr, fstat_ddf(nu, qr), s->sigma2, 1.0);
    rc = STATS_DDF_OK;
done:
    free(lc);
    free(v);
    free(d);
    free(pv);
    free(ptl);
    free(nu);
    free(g);
    return rc;
}

/* ---- Kenward-Roger ------------------------------------------------------------------ */

struct stats_ddf_kr {
    size_t p, npar;
    double sigma2;
    double *beta; /* p */
    double *phi;  /* p x p unadjusted */
    double *phia; /* p x p adjusted */
    double *pm;   /* npar blocks p x p: P_r = -X' V^-1 G_r V^-1 X */
    double *w;    /* npar x npar: 2 IE^-1 */
};

void stats_ddf_kr_free(stats_ddf_kr *k)
{
    if (!k)
        return;
    free(k->beta);
    free(k->phi);
    free(k->phia);
    free(k->pm);
    free(k->w);
    free(k);
}

const double *stats_ddf_kr_vcov_adj(const stats_ddf_kr *k) { return k ? k->phia : NULL; }

static size_t uf_find(size_t *parent, size_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

/* Everything the KR accumulation needs, allocated once for the largest block. */
typedef struct kr_work {
    size_t nbmax, qbmax, p, nrand;
    double *zb, *wb, *xb, *kk, *kinv, *y, *mm, *sy, *a, *b, *c2, *d2, *tq, *ea, *bea;
} kr_work;

static void kr_work_free(kr_work *w)
{
    free(w->zb);
    free(w->wb);
    free(w->xb);
    free(w->kk);
    free(w->kinv);
    free(w->y);
    free(w->mm);
    free(w->sy);
    free(w->a);
    free(w->b);
    free(w->c2);
    free(w->d2);
    free(w->tq);
    free(w->ea);
    free(w->bea);
}

static int kr_work_alloc(kr_work *w, size_t nb, size_t qb, size_t p, size_t nrand)
{
    memset(w, 0, sizeof *w);
    w->nbmax = nb;
    w->qbmax = qb;
    w->p = p;
    w->nrand = nrand;
    size_t mx = qb > p ? qb : p;
    w->zb = malloc(nb * qb * sizeof(double));
    w->wb = malloc(nb * qb * sizeof(double));
    w->xb = malloc(nb * p * sizeof(double));
    w->kk = malloc(qb * qb * sizeof(double));
    w->kinv = malloc(qb * qb * sizeof(double));
    w->y = malloc(nb * p * sizeof(double));
    w->mm = malloc(nb * qb * sizeof(double));
    w->sy = malloc(nb * p * sizeof(double));
    w->a = malloc(qb * p * sizeof(double));
    w->b = malloc(qb * qb * sizeof(double));
    w->c2 = malloc(qb * qb * sizeof(double));
    w->d2 = malloc(qb * p * sizeof(double));
    w->tq = malloc(qb * mx * sizeof(double));
    w->ea = malloc((nrand ? nrand : 1) * qb * p * sizeof(double));
    w->bea = malloc(qb * p * sizeof(double));
    if (!w->zb || !w->wb || !w->xb || !w->kk || !w->kinv || !w->y || !w->mm || !w->sy || !w->a || !w->b ||
        !w->c2 || !w->d2 || !w->tq || !w->ea || !w->bea) {
        kr_work_free(w);
        return STATS_DDF_E_NOMEM;
    }
    return STATS_DDF_OK;
}

/* out = V_b^-1 r for r nb x m: sigma^-2 (r - W K^-1 W' r), with K's Cholesky in kk. */
static void kr_sinv(const kr_work *w, size_t nb, size_t qb, double sigma2, const double *r, size_t m,
                    double *out)
{
    double *t = w->tq; /* qb x m */
    memset(t, 0, qb * m * sizeof *t);
    matmul_tn_acc(nb, qb, m, 1.0, w->wb, r, t);
    chol_solve(qb, w->kk, t, m);
    matmul(nb, qb, m, w->wb, t, out);
    for (size_t i = 0; i < nb * m; i++)
        out[i] = (r[i] - out[i]) / sigma2;
}

/* Index pairs (a, b) where E_r (the derivative pattern of element (i, j) of Sigma_t) is 1. */
static size_t kr_pairs(size_t i, size_t j, size_t pa[2], size_t pb[2])
{
    pa[0] = i;
    pb[0] = j;
    if (i == j)
        return 1;
    pa[1] = j;
    pb[1] = i;
    return 2;
}

typedef struct kr_layout {
    size_t nnodes, nblocks;
    size_t *node_off;    /* nterms + 1 */
    size_t *node_block;  /* per node, SIZE_MAX if no observation */
    size_t *node_col;    /* per node: first column within its block */
    size_t *block_nobs, *block_ncol;
    size_t *obs_start, *obs_list;   /* nblocks + 1, n */
    size_t *node_start, *node_list; /* nblocks + 1, nnodes */
} kr_layout;

static void kr_layout_free(kr_layout *lay)
{
    free(lay->node_off);
    free(lay->node_block);
    free(lay->node_col);
    free(lay->block_nobs);
    free(lay->block_ncol);
    free(lay->obs_start);
    free(lay->obs_list);
    free(lay->node_start);
    free(lay->node_list);
}

/* Blocks = connected components of the observation / random-effect-level graph. */
static int kr_layout_build(const stats_ddf_model *m, kr_layout *lay)
{
    memset(lay, 0, sizeof *lay);
    const size_t nt = m->nterms, n = m->n;
    lay->node_off = malloc((nt + 1) * sizeof(size_t));
    if (!lay->node_off)
        return STATS_DDF_E_NOMEM;
    lay->node_off[0] = 0;
    for (size_t t = 0; t < nt; t++)
        lay->node_off[t + 1] = lay->node_off[t] + m->terms[t].ngroups;
    const size_t G = lay->nnodes = lay->node_off[nt];
    size_t *parent = malloc(G * sizeof *parent);
    size_t *root_block = malloc(G * sizeof *root_block);
    lay->node_block = malloc(G * sizeof(size_t));
    lay->node_col = malloc(G * sizeof(size_t));
    lay->obs_list = malloc((n ? n : 1) * sizeof(size_t));
    lay->node_list = malloc((G ? G : 1) * sizeof(size_t));
    int rc = STATS_DDF_E_NOMEM;
    if (!parent || !root_block || !lay->node_block || !lay->node_col || !lay->obs_list || !lay->node_list)
        goto fail;
    for (size_t g = 0; g < G; g++) {
        parent[g] = g;
        root_block[g] = SIZE_MAX;
        lay->node_block[g] = SIZE_MAX;
    }
    for (size_t i = 0; i < n; i++) {
        size_t r0 = uf_find(parent, lay->node_off[0] + m->terms[0].level[i]);
        for (size_t t = 1; t < nt; t++) {
            size_t r = uf_find(parent, lay->node_off[t] + m->terms[t].level[i]);
            if (r != r0) {
                parent[r] = r0;
            }
        }
    }
    size_t nb = 0;
    for (size_t i = 0; i < n; i++) {
        size_t r = uf_find(parent, lay->node_off[0] + m->terms[0].level[i]);
        if (root_block[r] == SIZE_MAX)
            root_block[r] = nb++;
        for (size_t t = 0; t < nt; t++)
            lay->node_block[lay->node_off[t] + m->terms[t].level[i]] = root_block[r];
    }
    lay->nblocks = nb;
    lay->block_nobs = calloc(nb ? nb : 1, sizeof(size_t));
    lay->block_ncol = calloc(nb ? nb : 1, sizeof(size_t));
    lay->obs_start = calloc(nb + 1, sizeof(size_t));
    lay->node_start = calloc(nb + 1, sizeof(size_t));
    if (!lay->block_nobs || !lay->block_ncol || !lay->obs_start || !lay->node_start)
        goto fail;
    for (size_t i = 0; i < n; i++)
        lay->block_nobs[lay->node_block[lay->node_off[0] + m->terms[0].level[i]]]++;
    for (size_t b = 0; b < nb; b++)
        lay->obs_start[b + 1] = lay->obs_start[b] + lay->block_nobs[b];
    {
        size_t *fill = root_block; /* reuse as a cursor array (G >= nb) */
        for (size_t b = 0; b < nb; b++)
            fill[b] = lay->obs_start[b];
        for (size_t i = 0; i < n; i++)
            lay->obs_list[fill[lay->node_block[lay->node_off[0] + m->terms[0].level[i]]]++] = i;
        /* Nodes in term-then-level order within each block; columns laid out in that order. */
        for (size_t t = 0; t < nt; t++)
            for (size_t g = 0; g < m->terms[t].ngroups; g++) {
                size_t b = lay->node_block[lay->node_off[t] + g];
                if (b != SIZE_MAX)
                    lay->node_start[b + 1]++;
            }
        for (size_t b = 0; b < nb; b++)
            lay->node_start[b + 1] += lay->node_start[b];
        for (size_t b = 0; b < nb; b++)
            fill[b] = lay->node_start[b];
        for (size_t t = 0; t < nt; t++)
            for (size_t g = 0; g < m->terms[t].ngroups; g++) {
                size_t node = lay->node_off[t] + g, b = lay->node_block[node];
                if (b == SIZE_MAX)
                    continue;
                lay->node_list[fill[b]++] = node;
                lay->node_col[node] = lay->block_ncol[b];
                lay->block_ncol[b] += m->terms[t].k;
            }
    }
    free(parent);
    free(root_block);
    return STATS_DDF_OK;
fail:
    free(parent);
    free(root_block);
    kr_layout_free(lay);
    return rc;
}

static size_t node_term(const kr_layout *lay, size_t nt, size_t node)
{
    size_t t = 0;
    while (t + 1 < nt && node >= lay->node_off[t + 1])
        t++;
    return t;
}

/* F_t with F F' = Sigma_t / sigma^2 (symmetric square root; semi-definite Sigma allowed). */
static int kr_factor(const stats_ddf_reterm *t, double sigma2, double *f, double *scratch)
{
    const size_t k = t->k;
    double *a = scratch, *w = scratch + k * k, *v = scratch + k * k + k;
    for (size_t i = 0; i < k * k; i++)
        a[i] = t->sigma[i] / sigma2;
    for (size_t i = 0; i < k; i++)
        for (size_t j = 0; j < i; j++)
            if (fabs(a[i * k + j] - a[j * k + i]) > 1e-10 * (fabs(a[i * k + j]) + fabs(a[j * k + i]) + 1e-300))
                return STATS_DDF_E_SINGULAR;
    sym_eigen(k, a, w, v);
    double big = fmax(fabs(w[0]), 1.0);
    for (size_t j = 0; j < k; j++)
        if (w[j] < -1e-10 * big)
            return STATS_DDF_E_SINGULAR;
    for (size_t i = 0; i < k; i++)
        for (size_t j = 0; j < k; j++)
            f[i * k + j] = v[i * k + j] * sqrt(fmax(w[j], 0.0));
    return STATS_DDF_OK;
}

static int kr_check_model(const stats_ddf_model *m)
{
    if (!m || m->n == 0 || m->p == 0 || !m->x || !m->beta || !m->vcov || m->nterms == 0 || !m->terms ||
        !(m->sigma2 > 0.0) || !isfinite(m->sigma2))
        return STATS_DDF_E_ARG;
    if (!m->reml)
        return STATS_DDF_E_NOTREML;
    for (size_t t = 0; t < m->nterms; t++) {
        const stats_ddf_reterm *rt = &m->terms[t];
        if (rt->k == 0 || rt->ngroups == 0 || !rt->level || !rt->z || !rt->sigma || !all_finite(rt->k * rt->k, rt->sigma))
            return STATS_DDF_E_ARG;
        for (size_t i = 0; i < m->n; i++)
            if (rt->level[i] >= rt->ngroups)
                return STATS_DDF_E_ARG;
        if (!all_finite(m->n * rt->k, rt->z))
            return STATS_DDF_E_ARG;
    }
    if (!all_finite(m->n * m->p, m->x) || !all_finite(m->p * m->p, m->vcov) || !all_finite(m->p, m->beta))
        return STATS_DDF_E_ARG;
    return STATS_DDF_OK;
}

int stats_ddf_kr_alloc(const stats_ddf_model *m, stats_ddf_kr **out)
{
    if (!out)
        return STATS_DDF_E_ARG;
    *out = NULL;
    int rc = kr_check_model(m);
    if (rc)
        return rc;
    const size_t nt = m->nterms, p = m->p, pp = p * p;
    /* Parameters: lower-triangle elements of each Sigma_t by column, then sigma^2. */
    size_t nrand = 0, kmax = 0;
    for (size_t t = 0; t < nt; t++) {
        nrand += m->terms[t].k * (m->terms[t].k + 1) / 2;
        if (m->terms[t].k > kmax)
            kmax = m->terms[t].k;
    }
    const size_t npar = nrand + 1, res = nrand;
    kr_layout lay;
    if ((rc = kr_layout_build(m, &lay)))
        return rc;
    size_t nbmax = 0, qbmax = 0;
    for (size_t b = 0; b < lay.nblocks; b++) {
        if (lay.block_ncol[b] > STATS_DDF_KR_MAX_BLOCK_COLS ||
            (double)lay.block_nobs[b] * (double)lay.block_ncol[b] > (double)STATS_DDF_KR_MAX_BLOCK_CELLS) {
            kr_layout_free(&lay);
            return STATS_DDF_E_TOO_LARGE;
        }
        if (lay.block_nobs[b] > nbmax)
            nbmax = lay.block_nobs[b];
        if (lay.block_ncol[b] > qbmax)
            qbmax = lay.block_ncol[b];
    }
    kr_work w;
    if ((rc = kr_work_alloc(&w, nbmax, qbmax, p, nrand))) {
        kr_layout_free(&lay);
        return rc;
    }
    size_t *par_t = malloc(npar * sizeof *par_t), *par_i = malloc(npar * sizeof *par_i),
           *par_j = malloc(npar * sizeof *par_j);
    double *fac = malloc(nt * kmax * kmax * sizeof *fac), *scr = malloc((2 * kmax * kmax + kmax) * sizeof *scr);
    double *kt = calloc(npar * npar, sizeof *kt), *qm = calloc(npar * npar * pp, sizeof *qm);
    stats_ddf_kr *k = calloc(1, sizeof *k);
    double *ie = malloc(npar * npar * sizeof *ie), *iev = malloc(npar * sizeof *iev),
           *ievec = malloc(npar * npar * sizeof *ievec);
    double *u = calloc(pp, sizeof *u), *t1 = malloc(pp * sizeof *t1), *t2 = malloc(pp * sizeof *t2);
    rc = STATS_DDF_E_NOMEM;
    if (!par_t || !par_i || !par_j || !fac || !scr || !kt || !qm || !k || !ie || !iev || !ievec || !u || !t1 || !t2)
        goto done;
    k->p = p;
    k->npar = npar;
    k->sigma2 = m->sigma2;
    k->beta = malloc(p * sizeof *k->beta);
    k->phi = malloc(pp * sizeof *k->phi);
    k->phia = malloc(pp * sizeof *k->phia);
    k->pm = calloc(npar * pp, sizeof *k->pm);
    k->w = malloc(npar * npar * sizeof *k->w);
    if (!k->beta || !k->phi || !k->phia || !k->pm || !k->w)
        goto done;
    memcpy(k->beta, m->beta, p * sizeof *k->beta);
    memcpy(k->phi, m->vcov, pp * sizeof *k->phi);
    {
        size_t r = 0;
        for (size_t t = 0; t < nt; t++)
            for (size_t j = 0; j < m->terms[t].k; j++)
                for (size_t i = j; i < m->terms[t].k; i++) {
                    par_t[r] = t;
                    par_i[r] = i;
                    par_j[r] = j;
                    r++;
                }
    }
    for (size_t t = 0; t < nt; t++)
        if ((rc = kr_factor(&m->terms[t], m->sigma2, fac + t * kmax * kmax, scr)))
            goto done;

    const double s2 = m->sigma2;
    for (size_t b = 0; b < lay.nblocks; b++) {
        const size_t nb = lay.block_nobs[b], qb = lay.block_ncol[b];
        const size_t *obs = lay.obs_list + lay.obs_start[b];
        const size_t *nodes = lay.node_list + lay.node_start[b];
        const size_t nnb = lay.node_start[b + 1] - lay.node_start[b];
        memset(w.zb, 0, nb * qb * sizeof(double));
        memset(w.wb, 0, nb * qb * sizeof(double));
        for (size_t r = 0; r < nb; r++) {
            size_t i = obs[r];
            memcpy(w.xb + r * p, m->x + i * p, p * sizeof(double));
            for (size_t t = 0; t < nt; t++) {
                const stats_ddf_reterm *rt = &m->terms[t];
                size_t c0 = lay.node_col[lay.node_off[t] + rt->level[i]];
                const double *f = fac + t * kmax * kmax;
                for (size_t c = 0; c < rt->k; c++) {
                    w.zb[r * qb + c0 + c] += rt->z[i * rt->k + c];
                    double s = 0.0;
                    for (size_t c1 = 0; c1 < rt->k; c1++)
                        s += rt->z[i * rt->k + c1] * f[c1 * rt->k + c];
                    w.wb[r * qb + c0 + c] += s;
                }
            }
        }
        /* K = I + W'W and its inverse. */
        memset(w.kk, 0, qb * qb * sizeof(double));
        matmul_tn_acc(nb, qb, qb, 1.0, w.wb, w.wb, w.kk);
        for (size_t c = 0; c < qb; c++)
            w.kk[c * qb + c] += 1.0;
        if (chol(qb, w.kk)) {
            rc = STATS_DDF_E_SINGULAR;
            goto done;
        }
        for (size_t i = 0; i < qb * qb; i++)
            w.kinv[i] = 0.0;
        for (size_t c = 0; c < qb; c++)
            w.kinv[c * qb + c] = 1.0;
        chol_solve(qb, w.kk, w.kinv, qb);
        kr_sinv(&w, nb, qb, s2, w.xb, p, w.y);  /* V^-1 X */
        kr_sinv(&w, nb, qb, s2, w.zb, qb, w.mm); /* V^-1 Z */
        kr_sinv(&w, nb, qb, s2, w.y, p, w.sy);  /* V^-2 X */
        memset(w.a, 0, qb * p * sizeof(double));
        memset(w.b, 0, qb * qb * sizeof(double));
        memset(w.c2, 0, qb * qb * sizeof(double));
        memset(w.d2, 0, qb * p * sizeof(double));
        matmul_tn_acc(nb, qb, p, 1.0, w.zb, w.y, w.a);   /* Z'V^-1X */
        matmul_tn_acc(nb, qb, qb, 1.0, w.zb, w.mm, w.b); /* Z'V^-1Z */
        matmul_tn_acc(nb, qb, qb, 1.0, w.mm, w.mm, w.c2); /* Z'V^-2Z */
        matmul_tn_acc(nb, qb, p, 1.0, w.mm, w.y, w.d2);  /* Z'V^-2X */
        /* Residual parameter: G = I. */
        matmul_tn_acc(nb, p, p, -1.0, w.y, w.y, k->pm + res * pp);
        matmul_tn_acc(nb, p, p, 1.0, w.y, w.sy, qm + (res * npar + res) * pp);
        {
            double fro = 0.0;
            for (size_t i = 0; i < qb * qb; i++)
                fro += w.kinv[i] * w.kinv[i];
            kt[res * npar + res] += ((double)nb - (double)qb + fro) / (s2 * s2);
        }
        /* Random parameters. */
        for (size_t r = 0; r < nrand; r++) {
            double *ea = w.ea + r * qb * p;
            memset(ea, 0, qb * p * sizeof(double));
            size_t pa[2], pb[2], np = kr_pairs(par_i[r], par_j[r], pa, pb);
            for (size_t nd = 0; nd < nnb; nd++) {
                size_t node = nodes[nd];
                if (node_term(&lay, nt, node) != par_t[r])
                    continue;
                size_t c0 = lay.node_col[node];
                for (size_t e = 0; e < np; e++) {
                    const double *ab = w.a + (c0 + pb[e]) * p, *aa = w.a + (c0 + pa[e]) * p;
                    for (size_t j = 0; j < p; j++)
                        ea[(c0 + pa[e]) * p + j] += ab[j];
                    for (size_t i2 = 0; i2 < p; i2++)
                        for (size_t j = 0; j < p; j++)
                            k->pm[r * pp + i2 * p + j] -= aa[i2] * ab[j];
                    kt[r * npar + res] += w.c2[(c0 + pb[e]) * qb + c0 + pa[e]];
                }
            }
            matmul_tn_acc(qb, p, p, 1.0, ea, w.d2, qm + (r * npar + res) * pp);
        }
        for (size_t s = 0; s < nrand; s++) {
            matmul(qb, qb, p, w.b, w.ea + s * qb * p, w.bea);
            for (size_t r = 0; r <= s; r++)
                matmul_tn_acc(qb, p, p, 1.0, w.ea + r * qb * p, w.bea, qm + (r * npar + s) * pp);
        }
        for (size_t r = 0; r < nrand; r++)
            for (size_t s = r; s < nrand; s++) {
                size_t ra[2], rb[2], sa[2], sb[2];
                size_t nr = kr_pairs(par_i[r], par_j[r], ra, rb), ns = kr_pairs(par_i[s], par_j[s], sa, sb);
                double acc = 0.0;
                for (size_t g = 0; g < nnb; g++) {
                    if (node_term(&lay, nt, nodes[g]) != par_t[r])
                        continue;
                    size_t g0 = lay.node_col[nodes[g]];
                    for (size_t h = 0; h < nnb; h++) {
                        if (node_term(&lay, nt, nodes[h]) != par_t[s])
                            continue;
                        size_t h0 = lay.node_col[nodes[h]];
                        for (size_t e = 0; e < nr; e++)
                            for (size_t f = 0; f < ns; f++)
                                acc += w.b[(g0 + rb[e]) * qb + h0 + sa[f]] * w.b[(h0 + sb[f]) * qb + g0 + ra[e]];
                    }
                }
                kt[r * npar + s] += acc;
            }
    }
    /* Fill the symmetric halves: Kt, and Q_sr = Q_rs'. */
    for (size_t r = 0; r < npar; r++)
        for (size_t s = r + 1; s < npar; s++) {
            kt[s * npar + r] = kt[r * npar + s];
            const double *src = qm + (r * npar + s) * pp;
            double *dst = qm + (s * npar + r) * pp;
            for (size_t i = 0; i < p; i++)
                for (size_t j = 0; j < p; j++)
                    dst[j * p + i] = src[i * p + j];
        }
    /* Expected information (times 2) and W = 2 IE^-1, pseudo-inverse when near singular. */
    for (size_t r = 0; r < npar; r++)
        for (size_t s = r; s < npar; s++) {
            double tq = 0.0;
            const double *q = qm + (r * npar + s) * pp;
            for (size_t i = 0; i < pp; i++)
                tq += k->phi[i] * q[i];
            matmul(p, p, p, k->phi, k->pm + r * pp, t1);
            matmul(p, p, p, k->phi, k->pm + s * pp, t2);
            ie[r * npar + s] = ie[s * npar + r] = kt[r * npar + s] - 2.0 * tq + trace_prod(p, t1, t2);
        }
    if (!all_finite(npar * npar, ie)) {
        rc = STATS_DDF_E_NUMERIC;
        goto done;
    }
    sym_eigen(npar, ie, iev, ievec);
    {
        double mina = INFINITY, maxa = 0.0;
        for (size_t i = 0; i < npar; i++) {
            mina = fmin(mina, fabs(iev[i]));
            maxa = fmax(maxa, fabs(iev[i]));
        }
        double cut = mina > 1e-10 ? 0.0 : sqrt(DBL_EPSILON) * maxa;
        memset(k->w, 0, npar * npar * sizeof(double));
        for (size_t e = 0; e < npar; e++) {
            if (!(fabs(iev[e]) > cut))
                continue;
            for (size_t i = 0; i < npar; i++)
                for (size_t j = 0; j < npar; j++)
                    k->w[i * npar + j] += 2.0 * ievec[i * npar + e] * ievec[j * npar + e] / iev[e];
        }
    }
    /* U = sum_rs W_rs (Q_rs - P_r Phi P_s); Phi_A = Phi + 2 Phi U Phi. */
    for (size_t r = 0; r < npar; r++)
        for (size_t s = 0; s < npar; s++) {
            double wrs = k->w[r * npar + s];
            if (wrs == 0.0)
                continue;
            matmul(p, p, p, k->pm + r * pp, k->phi, t1);
            matmul(p, p, p, t1, k->pm + s * pp, t2);
            const double *q = qm + (r * npar + s) * pp;
            for (size_t i = 0; i < pp; i++)
                u[i] += wrs * (q[i] - t2[i]);
        }
    matmul(p, p, p, k->phi, u, t1);
    matmul(p, p, p, t1, k->phi, t2);
    for (size_t i = 0; i < pp; i++)
        k->phia[i] = k->phi[i] + 2.0 * t2[i];
    rc = all_finite(pp, k->phia) ? STATS_DDF_OK : STATS_DDF_E_NUMERIC;
done:
    kr_work_free(&w);
    kr_layout_free(&lay);
    free(par_t);
    free(par_i);
    free(par_j);
    free(fac);
    free(scr);
    free(kt);
    free(qm);
    free(ie);
    free(iev);
    free(ievec);
    free(u);
    free(t1);
    free(t2);
    if (rc) {
        stats_ddf_kr_free(k);
        return rc;
    }
    *out = k;
    return STATS_DDF_OK;
}

/* pbkrtest's .KR_adjust / Lb_ddf for L (q x p, full row rank): df2 and the F scaling. */
static int kr_df(const stats_ddf_kr *k, const double *L, size_t q, double *df2, double *fscale)
{
    const size_t p = k->p, pp = p * p, np = k->npar;
    double *lc = malloc(q * p * sizeof *lc), *v = malloc(q * q * sizeof *v), *sl = malloc(q * p * sizeof *sl);
    double *theta = malloc(pp * sizeof *theta), *tp = malloc(pp * sizeof *tp), *t1 = malloc(pp * sizeof *t1);
    double *uu = malloc(np * pp * sizeof *uu), *tr = malloc(np * sizeof *tr);
    int rc = STATS_DDF_E_NOMEM;
    if (!lc || !v || !sl || !theta || !tp || !t1 || !uu || !tr)
        goto done;
    lcl(p, q, L, k->phi, lc, v);
    rc = STATS_DDF_E_SINGULAR;
    if (chol(q, v))
        goto done;
    memcpy(sl, L, q * p * sizeof *sl);
    chol_solve(q, v, sl, p); /* (L Phi L')^-1 L */
    memset(theta, 0, pp * sizeof *theta);
    matmul_tn_acc(q, p, p, 1.0, L, sl, theta); /* Theta = L'(L Phi L')^-1 L */
    matmul(p, p, p, theta, k->phi, tp);
    for (size_t r = 0; r < np; r++) {
        matmul(p, p, p, tp, k->pm + r * pp, t1);
        matmul(p, p, p, t1, k->phi, uu + r * pp);
        tr[r] = 0.0;
        for (size_t i = 0; i < p; i++)
            tr[r] += uu[r * pp + i * p + i];
    }
    double a1 = 0.0, a2 = 0.0;
    for (size_t i = 0; i < np; i++)
        for (size_t j = i; j < np; j++) {
            double e = i == j ? 1.0 : 2.0, wij = k->w[i * np + j];
            a1 += e * wij * tr[i] * tr[j];
            a2 += e * wij * trace_prod(p, uu + i * pp, uu + j * pp);
        }
    double qd = (double)q;
    double bb = (a1 + 6.0 * a2) / (2.0 * qd);
    double g = ((qd + 1.0) * a1 - (qd + 4.0) * a2) / ((qd + 2.0) * a2);
    double den = 3.0 * qd + 2.0 * (1.0 - g);
    double c1 = g / den, c2 = (qd - g) / den, c3 = (qd + 2.0 - g) / den;
    double v0 = 1.0 + c1 * bb, v1 = 1.0 - c2 * bb, v2 = 1.0 - c3 * bb;
    if (fabs(v0) < 1e-10)
        v0 = 0.0;
    double x = 1.0 - a2 / qd;
    double ratio = (fabs(x) < 1e-14 && fabs(v1) < 1e-14) ? 1.0 : x / v1;
    double rho = ratio * ratio * v0 / v2 / qd;
    double d2 = 4.0 + (qd + 2.0) / (qd * rho - 1.0);
    *df2 = d2;
    *fscale = fabs(d2 - 4.0) < 1e-2 ? 1.0 : d2 * (1.0 - a2 / qd) / (d2 - 2.0);
    rc = isnan(d2) || isnan(*fscale) ? STATS_DDF_E_NUMERIC : STATS_DDF_OK;
done:
    free(lc);
    free(v);
    free(sl);
    free(theta);
    free(tp);
    free(t1);
    free(uu);
    free(tr);
    return rc;
}

int stats_ddf_kr_contrast(const stats_ddf_kr *k, const double *l, stats_ddf_ttest *out)
{
    if (!k || !l || !out || !all_finite(k->p, l))
        return STATS_DDF_E_ARG;
    double var = qform2(k->p, l, k->phia, l);
    if (!(var > 0.0))
        return STATS_DDF_E_SINGULAR;
    double df, fs;
    int rc = kr_df(k, l, 1, &df, &fs);
    if (rc)
        return rc;
    fill_ttest(out, dot(k->p, l, k->beta), var, df);
    return STATS_DDF_OK;
}

int stats_ddf_kr_df(void *ctx, const double *l, double *df)
{
    if (!ctx || !df)
        return STATS_DDF_E_ARG;
    stats_ddf_ttest t;
    int rc = stats_ddf_kr_contrast((const stats_ddf_kr *)ctx, l, &t);
    if (rc)
        return rc;
    *df = t.df;
    return STATS_DDF_OK;
}

/* Wald = b'(L C L')^-1 b, b = L beta. */
static int wald(size_t p, const double *beta, const double *c, const double *L, size_t q, double *out)
{
    double *lc = malloc(q * p * sizeof *lc), *v = malloc(q * q * sizeof *v), *b = malloc(q * sizeof *b);
    double *bs = malloc(q * sizeof *bs);
    int rc = STATS_DDF_E_NOMEM;
    if (!lc || !v || !b || !bs)
        goto done;
    lcl(p, q, L, c, lc, v);
    rc = STATS_DDF_E_SINGULAR;
    if (chol(q, v))
        goto done;
    for (size_t i = 0; i < q; i++)
        bs[i] = b[i] = dot(p, L + i * p, beta);
    chol_solve(q, v, bs, 1);
    *out = dot(q, b, bs);
    rc = STATS_DDF_OK;
done:
    free(lc);
    free(v);
    free(b);
    free(bs);
    return rc;
}

int stats_ddf_kr_ftest(const stats_ddf_kr *k, const double *L, size_t q, stats_ddf_ftest *out)
{
    if (!k || !L || !out || q == 0 || !all_finite(q * k->p, L))
        return STATS_DDF_E_ARG;
    double df2, fs, w;
    int rc = kr_df(k, L, q, &df2, &fs);
    if (rc)
        return rc;
    if ((rc = wald(k->p, k->beta, k->phia, L, q, &w)))
        return rc;
    fill_ftest(out, fs * w / (double)q, (double)q, df2, k->sigma2, fs);
    return STATS_DDF_OK;
}

/* ---- Wald tests with a given df ----------------------------------------------------- */

int stats_ddf_wald_contrast(size_t p, const double *beta, const double *vcov, const double *l, double df,
                      stats_ddf_ttest *out)
{
    if (p == 0 || !beta || !vcov || !l || !out || !(df > 0.0) || !all_finite(p, l))
        return STATS_DDF_E_ARG;
    double var = qform2(p, l, vcov, l);
    if (!(var > 0.0))
        return STATS_DDF_E_SINGULAR;
    fill_ttest(out, dot(p, l, beta), var, df);
    return STATS_DDF_OK;
}

int stats_ddf_wald_ftest(size_t p, const double *beta, const double *vcov, const double *L, size_t q, double df,
                   double sigma2, stats_ddf_ftest *out)
{
    if (p == 0 || !beta || !vcov || !L || !out || q == 0 || !(df > 0.0) || !all_finite(q * p, L))
        return STATS_DDF_E_ARG;
    double w;
    int rc = wald(p, beta, vcov, L, q, &w);
    if (rc)
        return rc;
    fill_ftest(out, w / (double)q, (double)q, df, sigma2, 1.0);
    return STATS_DDF_OK;
}

/* ---- containment -------------------------------------------------------------------- */

/* Adds column c (length n) to the orthonormal basis qb (n x *rank, column-major by basis
 * vector) if its part outside the basis exceeds 1e-7 of ref, the norm of the column before
 * anything was projected out of it; classical Gram-Schmidt applied twice for stability.
 * Returns 1 when the rank grew. */
static int basis_add_ref(size_t n, double *qb, size_t *rank, double *c, double ref)
{
    if (!(ref > 0.0))
        return 0;
    for (size_t i = 0; i < n; i++)
        c[i] /= ref;
    for (int pass = 0; pass < 2; pass++)
        for (size_t k = 0; k < *rank; k++) {
            const double *q = qb + k * n;
            double t = dot(n, q, c);
            for (size_t i = 0; i < n; i++)
                c[i] -= t * q[i];
        }
    double nr = sqrt(dot(n, c, c));
    if (!(nr > 1e-7))
        return 0;
    double *dst = qb + *rank * n;
    for (size_t i = 0; i < n; i++)
        dst[i] = c[i] / nr;
    (*rank)++;
    return 1;
}

/* basis_add_ref against c's own norm: c is added when it is independent of the basis. */
static int basis_add(size_t n, double *qb, size_t *rank, double *c)
{
    return basis_add_ref(n, qb, rank, c, sqrt(dot(n, c, c)));
}

/* All effects on terms with the same grouping (equal level vectors): Z is block diagonal
 * by group, so ranks can be taken group by group. */
static int one_grouping(const stats_ddf_model *m, size_t neff, const stats_ddf_reffect *eff)
{
    const stats_ddf_reterm *t0 = &m->terms[eff[0].term];
    for (size_t e = 1; e < neff; e++) {
        const stats_ddf_reterm *t = &m->terms[eff[e].term];
        if (t->ngroups != t0->ngroups)
            return 0;
        if (t->level != t0->level && memcmp(t->level, t0->level, m->n * sizeof *t->level) != 0)
            return 0;
    }
    return 1;
}

/* Sequential rank contributions by dense Gram-Schmidt over [X Z_1 Z_2 ...]. */
static int contain_dense(const stats_ddf_model *m, size_t neff, const stats_ddf_reffect *eff, const size_t *order,
                         size_t maxrank, double *contrib, size_t *rank_out)
{
    const size_t n = m->n, p = m->p;
    double *qb = malloc(n * (maxrank ? maxrank : 1) * sizeof *qb), *col = malloc(n * sizeof *col);
    if (!qb || !col) {
        free(qb);
        free(col);
        return STATS_DDF_E_NOMEM;
    }
    size_t rank = 0;
    for (size_t j = 0; j < p; j++) {
        for (size_t i = 0; i < n; i++)
            col[i] = m->x[i * p + j];
        if (rank < maxrank)
            basis_add(n, qb, &rank, col);
    }
    for (size_t o = 0; o < neff; o++) {
        const stats_ddf_reffect *ef = &eff[order[o]];
        const stats_ddf_reterm *rt = &m->terms[ef->term];
        size_t before = rank;
        for (size_t g = 0; g < rt->ngroups; g++)
            for (size_t c = 0; c < ef->ncols; c++) {
                for (size_t i = 0; i < n; i++)
                    col[i] = rt->level[i] == g ? rt->z[i * rt->k + ef->cols[c]] : 0.0;
                if (rank < maxrank)
                    basis_add(n, qb, &rank, col);
            }
        contrib[order[o]] = (double)(rank - before);
    }
    free(qb);
    free(col);
    *rank_out = rank;
    return STATS_DDF_OK;
}

/* The same for one grouping factor, in O(n (p^2 + k^2)) per effect:
 * rank([X Z]) = rank(Z) + rank((I - P_Z) X), with Z's rank and projection per group. */
static int contain_grouped(const stats_ddf_model *m, size_t neff, const stats_ddf_reffect *eff, const size_t *order,
                           double *contrib, size_t *rank_out)
{
    const size_t n = m->n, p = m->p;
    const stats_ddf_reterm *t0 = &m->terms[eff[0].term];
    const size_t G = t0->ngroups;
    size_t ktot = 0;
    for (size_t e = 0; e < neff; e++)
        ktot += eff[e].ncols;
    size_t *gstart = calloc(G + 1, sizeof *gstart), *rows = malloc(n * sizeof *rows), *fill = malloc(G * sizeof *fill);
    size_t *rg = calloc(G, sizeof *rg);
    double *bas = malloc(n * ktot * sizeof *bas), *v = malloc(n * sizeof *v), *xb = malloc(n * p * sizeof *xb);
    double *xres = malloc(n * sizeof *xres), *xnorm = malloc(p * sizeof *xnorm);
    int rc = STATS_DDF_E_NOMEM;
    if (!gstart || !rows || !fill || !rg || !bas || !v || !xb || !xres || !xnorm)
        goto done;
    for (size_t i = 0; i < n; i++)
        gstart[t0->level[i] + 1]++;
    for (size_t g = 0; g < G; g++)
        gstart[g + 1] += gstart[g];
    memcpy(fill, gstart, G * sizeof *fill);
    for (size_t i = 0; i < n; i++)
        rows[fill[t0->level[i]]++] = i;
    for (size_t j = 0; j < p; j++) {
        double s = 0.0;
        for (size_t i = 0; i < n; i++)
            s += m->x[i * p + j] * m->x[i * p + j];
        xnorm[j] = sqrt(s);
    }
    size_t zrank = 0, prev = 0;
    for (size_t step = 0; step <= neff; step++) {
        if (step > 0) {
            const stats_ddf_reffect *ef = &eff[order[step - 1]];
            const stats_ddf_reterm *rt = &m->terms[ef->term];
            for (size_t g = 0; g < G; g++) {
                size_t ng = gstart[g + 1] - gstart[g];
                double *bg = bas + gstart[g] * ktot;
                for (size_t c = 0; c < ef->ncols; c++) {
                    for (size_t r = 0; r < ng; r++)
                        v[r] = rt->z[rows[gstart[g] + r] * rt->k + ef->cols[c]];
                    if (rg[g] < ng && basis_add(ng, bg, &rg[g], v))
                        zrank++;
                }
            }
        }
        /* X with the span of the Z columns so far removed, group by group; its rank. */
        size_t xrank = 0;
        for (size_t j = 0; j < p; j++) {
            for (size_t g = 0; g < G; g++) {
                size_t ng = gstart[g + 1] - gstart[g];
                const double *bg = bas + gstart[g] * ktot;
                double *out = xres + gstart[g];
                for (size_t r = 0; r < ng; r++)
                    out[r] = m->x[rows[gstart[g] + r] * p + j];
                for (int pass = 0; pass < 2; pass++)
                    for (size_t k = 0; k < rg[g]; k++) {
                        double d = dot(ng, bg + k * ng, out);
                        for (size_t r = 0; r < ng; r++)
                            out[r] -= d * bg[k * ng + r];
                    }
            }
            basis_add_ref(n, xb, &xrank, xres, xnorm[j]);
        }
        size_t total = zrank + xrank;
        if (step > 0)
            contrib[order[step - 1]] = (double)(total - prev);
        prev = total;
    }
    *rank_out = prev;
    rc = STATS_DDF_OK;
done:
    free(gstart);
    free(rows);
    free(fill);
    free(rg);
    free(bas);
    free(v);
    free(xb);
    free(xres);
    free(xnorm);
    return rc;
}

static int vars_subset(const stats_ddf_term *f, const stats_ddf_reffect *e)
{
    for (size_t i = 0; i < f->nvars; i++) {
        int found = 0;
        for (size_t j = 0; j < e->nvars && !found; j++)
            found = strcmp(f->vars[i], e->vars[j]) == 0;
        if (!found)
            return 0;
    }
    return 1;
}

int stats_ddf_contain(const stats_ddf_model *m, size_t nfix, const stats_ddf_term *fix, size_t neff, const stats_ddf_reffect *eff,
                double *df_out)
{
    if (!m || !m->x || m->n == 0 || m->p == 0 || !df_out || (nfix && !fix) || (neff && !eff) ||
        (neff && !m->terms))
        return STATS_DDF_E_ARG;
    const size_t n = m->n, p = m->p;
    size_t mcols = p;
    for (size_t e = 0; e < neff; e++) {
        if (eff[e].term >= m->nterms || eff[e].ncols == 0 || !eff[e].cols || (eff[e].nvars && !eff[e].vars))
            return STATS_DDF_E_ARG;
        const stats_ddf_reterm *rt = &m->terms[eff[e].term];
        if (!rt->level || !rt->z)
            return STATS_DDF_E_ARG;
        for (size_t c = 0; c < eff[e].ncols; c++)
            if (eff[e].cols[c] >= rt->k)
                return STATS_DDF_E_ARG;
        for (size_t i = 0; i < n; i++)
            if (rt->level[i] >= rt->ngroups)
                return STATS_DDF_E_ARG;
        mcols += rt->ngroups * eff[e].ncols;
    }
    for (size_t f = 0; f < nfix; f++)
        if (fix[f].nvars && !fix[f].vars)
            return STATS_DDF_E_ARG;
    size_t *order = malloc((neff ? neff : 1) * sizeof *order);
    double *contrib = malloc((neff ? neff : 1) * sizeof *contrib);
    size_t rank = 0;
    int rc = STATS_DDF_E_NOMEM;
    if (!order || !contrib)
        goto done;
    /* Stable order: fewer variables first, then as given. */
    for (size_t e = 0; e < neff; e++) {
        size_t j = e;
        while (j > 0 && eff[order[j - 1]].nvars > eff[e].nvars) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = e;
    }
    if (neff > 0 && one_grouping(m, neff, eff)) {
        rc = contain_grouped(m, neff, eff, order, contrib, &rank);
    } else {
        size_t maxrank = mcols < n ? mcols : n;
        rc = STATS_DDF_E_TOO_LARGE;
        if ((double)n * (double)(maxrank + 1) > (double)STATS_DDF_CONTAIN_MAX_CELLS)
            goto done;
        rc = contain_dense(m, neff, eff, order, maxrank, contrib, &rank);
    }
    if (rc)
        goto done;
    double resid = (double)(n - rank);
    for (size_t f = 0; f < nfix; f++) {
        double best = INFINITY;
        for (size_t e = 0; e < neff; e++)
            if (vars_subset(&fix[f], &eff[e]) && contrib[e] < best)
                best = contrib[e];
        df_out[f] = isinf(best) ? resid : best;
    }
    rc = STATS_DDF_OK;
done:
    free(order);
    free(contrib);
    return rc;
}

/* ---- Type III contrasts (lmerTest's extract_contrasts_type3) ------------------------ */

/* R's zapsmall(x, digits = 7) over a whole array: rounding to 7 significant digits of the
 * largest element, so that exact zeros and simple fractions come out as lmerTest's. */
static void zapsmall7(double *a, size_t len)
{
    double mx = 0.0;
    for (size_t i = 0; i < len; i++)
        if (isfinite(a[i]))
            mx = fmax(mx, fabs(a[i]));
    int digits = 7;
    if (mx > 0.0) {
        int d = 7 - (int)ceil(log10(mx));
        digits = d > 0 ? d : 0;
    }
    double sc = pow(10.0, digits);
    for (size_t i = 0; i < len; i++)
        a[i] = round(a[i] * sc) / sc;
}

static int has_var(const stats_ddf_term *t, const char *v, int numeric_only)
{
    for (size_t i = 0; i < t->nvars; i++)
        if (strcmp(t->vars[i], v) == 0 && (!numeric_only || (t->numeric && t->numeric[i])))
            return 1;
    return 0;
}

/* lmerTest's term_contain: a is contained in b. */
static int t3_contained(const stats_ddf_term *a, const stats_ddf_term *b)
{
    if (b->nvars <= a->nvars)
        return 0;
    for (size_t i = 0; i < a->nvars; i++)
        if (!has_var(b, a->vars[i], 0))
            return 0;
    for (size_t i = 0; i < a->nvars; i++) /* same numeric variables both ways */
        if (a->numeric && a->numeric[i] && !has_var(b, a->vars[i], 1))
            return 0;
    for (size_t i = 0; i < b->nvars; i++)
        if (b->numeric && b->numeric[i] && !has_var(a, b->vars[i], 1))
            return 0;
    return 1;
}

int stats_ddf_type3_contrasts(size_t n, size_t p, const double *x, size_t prd, const double *rdx, const long *rd_to_x,
                        size_t nterms, const stats_ddf_term *terms, double *L, size_t *nrows)
{
    if (n == 0 || p == 0 || !x || !L || !nrows || (nterms && !terms) || !all_finite(n * p, x))
        return STATS_DDF_E_ARG;
    size_t total = 0;
    for (size_t t = 0; t < nterms; t++) {
        if (!terms[t].coef || terms[t].ncoef == 0 || (terms[t].nvars && !terms[t].vars))
            return STATS_DDF_E_ARG;
        for (size_t i = 0; i < terms[t].ncoef; i++)
            if (terms[t].coef[i] >= p)
                return STATS_DDF_E_ARG;
        total += terms[t].ncoef;
    }
    const int type1 = p <= 1 || nterms <= 1;
    if (!type1 && (prd == 0 || !rdx || !rd_to_x || !all_finite(n * prd, rdx)))
        return STATS_DDF_E_ARG;
    double *xtx = malloc(p * p * sizeof *xtx);
    double *g = type1 ? NULL : malloc(p * prd * sizeof *g);     /* (X'X)^-1 X' rdX, then L0' */
    double *l0 = type1 ? NULL : malloc(prd * p * sizeof *l0);   /* prd x p */
    double *lp = malloc(p * p * sizeof *lp);
    double *qb = type1 ? NULL : malloc(prd * p * sizeof *qb), *col = type1 ? NULL : malloc(prd * sizeof *col);
    size_t *order = malloc((nterms ? nterms : 1) * sizeof *order);
    int rc = STATS_DDF_E_NOMEM;
    if (!xtx || !lp || !order || (!type1 && (!g || !l0 || !qb || !col)))
        goto done;
    memset(xtx, 0, p * p * sizeof *xtx);
    matmul_tn_acc(n, p, p, 1.0, x, x, xtx);
    rc = STATS_DDF_E_SINGULAR;
    if (chol(p, xtx))
        goto done;
    if (type1) {
        /* Doolittle X'X = U' D U with U unit upper triangular: U = (C D^-1/2)'; like
         * lmerTest's doolittle(), entries below 1e-6 in magnitude are set to 0. */
        for (size_t i = 0; i < p; i++)
            for (size_t j = 0; j < p; j++) {
                double u = j >= i ? xtx[j * p + i] / xtx[i * p + i] : 0.0;
                lp[i * p + j] = fabs(u) < 1e-6 ? 0.0 : u;
            }
        size_t row = 0;
        for (size_t t = 0; t < nterms; t++) {
            for (size_t i = 0; i < terms[t].ncoef; i++)
                memcpy(L + (row + i) * p, lp + terms[t].coef[i] * p, p * sizeof *L);
            nrows[t] = terms[t].ncoef;
            row += terms[t].ncoef;
        }
        rc = STATS_DDF_OK;
        goto done;
    }
    memset(g, 0, p * prd * sizeof *g);
    matmul_tn_acc(n, p, prd, 1.0, x, rdx, g);
    chol_solve(p, xtx, g, prd);
    for (size_t j = 0; j < prd; j++)
        for (size_t c = 0; c < p; c++)
            l0[j * p + c] = g[c * prd + j];
    zapsmall7(l0, prd * p);
    /* Highest order first (stable among equals). */
    for (size_t t = 0; t < nterms; t++) {
        size_t j = t;
        while (j > 0 && terms[order[j - 1]].nvars < terms[t].nvars) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = t;
    }
    for (size_t o = 0; o < nterms; o++) {
        const stats_ddf_term *tt = &terms[order[o]];
        size_t rank = 0;
        int any = 0;
        for (size_t u = 0; u < nterms; u++) {
            if (u == order[o] || !t3_contained(tt, &terms[u]))
                continue;
            any = 1;
            for (size_t i = 0; i < terms[u].ncoef; i++) {
                for (size_t j = 0; j < prd; j++)
                    col[j] = l0[j * p + terms[u].coef[i]];
                if (rank < p)
                    basis_add(prd, qb, &rank, col);
            }
        }
        if (!any)
            continue;
        double *blk = g; /* reuse: prd x ncoef residual block */
        for (size_t i = 0; i < tt->ncoef; i++) {
            for (size_t j = 0; j < prd; j++)
                col[j] = l0[j * p + tt->coef[i]];
            for (int pass = 0; pass < 2; pass++)
                for (size_t k = 0; k < rank; k++) {
                    double d = dot(prd, qb + k * prd, col);
                    for (size_t j = 0; j < prd; j++)
                        col[j] -= d * qb[k * prd + j];
                }
            for (size_t j = 0; j < prd; j++)
                blk[j * tt->ncoef + i] = col[j];
        }
        zapsmall7(blk, prd * tt->ncoef);
        for (size_t i = 0; i < tt->ncoef; i++)
            for (size_t j = 0; j < prd; j++)
                l0[j * p + tt->coef[i]] = blk[j * tt->ncoef + i];
    }
    /* Rows of L0 that are columns of X, in X's order. */
    rc = STATS_DDF_E_ARG;
    for (size_t c = 0; c < p; c++) {
        size_t j = 0;
        while (j < prd && rd_to_x[j] != (long)c)
            j++;
        if (j == prd)
            goto done;
        memcpy(lp + c * p, l0 + j * p, p * sizeof *lp);
    }
    {
        size_t row = 0;
        for (size_t t = 0; t < nterms; t++) {
            size_t kept = 0;
            for (size_t i = 0; i < terms[t].ncoef; i++) {
                double *dst = L + (row + kept) * p, s = 0.0;
                for (size_t c = 0; c < p; c++) {
                    dst[c] = lp[c * p + terms[t].coef[i]];
                    s += fabs(dst[c]);
                }
                if (s > 1e-8)
                    kept++;
            }
            nrows[t] = kept;
            row += terms[t].ncoef;
        }
    }
    rc = STATS_DDF_OK;
done:
    free(xtx);
    free(g);
    free(l0);
    free(lp);
    free(qb);
    free(col);
    free(order);
    return rc;
}
