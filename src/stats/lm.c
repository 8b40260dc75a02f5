/* lm.c - weighted least squares as R's lm() (contract in lm.h; MODEL.md section 9). */
#include "stats/lm.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct stats_lm_fit {
    const stats_design *d;
    size_t n_all, n, p;
    double *beta, *vcov, *fitted, *resid;
    double sigma, df, loglik, r2, r2adj;
};

static const char *const lm_messages[STATS_LM_STATUS_COUNT] = {
    [STATS_LM_OK] = "ok",
    [STATS_LM_E_NOMEM] = "out of memory",
    [STATS_LM_E_ARG] = "invalid argument",
    [STATS_LM_E_WEIGHT] = "a weight is negative or not finite",
    [STATS_LM_E_DF] = "no residual degrees of freedom (as many coefficients as rows)",
    [STATS_LM_E_NUMERIC] = "X'WX is not positive definite",
};

const char *stats_lm_strerror(int status)
{
    return status >= 0 && status < STATS_LM_STATUS_COUNT ? lm_messages[status] : "unknown status";
}

void stats_lm_free(stats_lm_fit *fit)
{
    if (!fit)
        return;
    free(fit->beta);
    free(fit->vcov);
    free(fit->fitted);
    free(fit->resid);
    free(fit);
}

static int fail(stats_lm_error *err, int status, const char *msg)
{
    if (err)
        snprintf(err->msg, sizeof err->msg, "%s", msg);
    return status;
}

/* In-place Cholesky A = R'R (upper R in the upper triangle), p x p; 0 when positive definite. */
static int cholesky(double *A, size_t p)
{
    for (size_t j = 0; j < p; j++) {
        for (size_t i = 0; i <= j; i++) {
            double s = A[i * p + j];
            for (size_t k = 0; k < i; k++)
                s -= A[k * p + i] * A[k * p + j];
            if (i == j) {
                if (!(s > 0))
                    return -1;
                A[j * p + j] = sqrt(s);
            } else {
                A[i * p + j] = s / A[i * p + i];
            }
        }
    }
    return 0;
}

/* (R'R)^-1 from the upper factor R, into out (p x p, symmetric). */
static void chol_inverse(const double *R, size_t p, double *out, double *Rinv)
{
    memset(Rinv, 0, p * p * sizeof *Rinv);
    for (size_t j = 0; j < p; j++) {
        Rinv[j * p + j] = 1 / R[j * p + j];
        for (size_t i = j; i-- > 0;) {
            double s = 0;
            for (size_t k = i + 1; k <= j; k++)
                s += R[i * p + k] * Rinv[k * p + j];
            Rinv[i * p + j] = -s / R[i * p + i];
        }
    }
    for (size_t a = 0; a < p; a++)
        for (size_t b = 0; b < p; b++) {
            double s = 0;
            for (size_t k = a > b ? a : b; k < p; k++)
                s += Rinv[a * p + k] * Rinv[b * p + k];
            out[a * p + b] = s;
        }
}

int stats_lm_fit_design(const stats_design *d, const double *w, stats_lm_fit **out, stats_lm_error *err)
{
    if (err)
        err->msg[0] = 0;
    if (!out)
        return STATS_LM_E_ARG;
    *out = NULL;
    if (!d)
        return STATS_LM_E_ARG;
    size_t n = stats_design_n(d), p = stats_design_p(d), nw = 0;
    const double *X = stats_design_X(d), *y = stats_design_y(d);
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1;
        if (!isfinite(wi) || wi < 0) {
            if (err)
                snprintf(err->msg, sizeof err->msg, "weight %g at row %zu is negative or not finite", wi, i + 1);
            return STATS_LM_E_WEIGHT;
        }
        nw += wi > 0;
    }
    if (nw <= p)
        return fail(err, STATS_LM_E_DF, lm_messages[STATS_LM_E_DF]);
    stats_lm_fit *f = calloc(1, sizeof *f);
    double *A = calloc(p * p, sizeof *A), *Rinv = malloc(p * p * sizeof *Rinv), *xty = calloc(p, sizeof *xty);
    int rc = STATS_LM_E_NOMEM;
    if (!f || !A || !Rinv || !xty)
        goto done;
    f->d = d;
    f->n_all = n;
    f->n = nw;
    f->p = p;
    f->beta = calloc(p, sizeof *f->beta);
    f->vcov = malloc(p * p * sizeof *f->vcov);
    f->fitted = malloc(n * sizeof *f->fitted);
    f->resid = malloc(n * sizeof *f->resid);
    if (!f->beta || !f->vcov || !f->fitted || !f->resid)
        goto done;
    double sw = 0, swy = 0, slogw = 0;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1;
        if (wi == 0)
            continue;
        const double *x = X + i * p;
        for (size_t a = 0; a < p; a++) {
            xty[a] += wi * x[a] * y[i];
            for (size_t b = a; b < p; b++)
                A[a * p + b] += wi * x[a] * x[b];
        }
        sw += wi;
        swy += wi * y[i];
        slogw += log(wi);
    }
    rc = STATS_LM_E_NUMERIC;
    if (cholesky(A, p)) {
        fail(err, rc, lm_messages[rc]);
        goto done;
    }
    /* (X'WX)^-1 */
    chol_inverse(A, p, f->vcov, Rinv);
    for (size_t a = 0; a < p; a++) {
        double s = 0;
        for (size_t b = 0; b < p; b++)
            s += f->vcov[a * p + b] * xty[b];
        f->beta[a] = s;
    }
    double rss = 0, tss = 0, ybar = stats_design_has_intercept(d) ? swy / sw : 0;
    for (size_t i = 0; i < n; i++) {
        double e = 0, wi = w ? w[i] : 1;
        for (size_t j = 0; j < p; j++)
            e += X[i * p + j] * f->beta[j];
        f->fitted[i] = e;
        f->resid[i] = y[i] - e;
        rss += wi * f->resid[i] * f->resid[i];
        tss += wi * (y[i] - ybar) * (y[i] - ybar);
    }
    f->df = (double)(nw - p);
    double s2 = rss / f->df;
    f->sigma = sqrt(s2);
    for (size_t k = 0; k < p * p; k++)
        f->vcov[k] *= s2;
    double dn = (double)nw;
    f->loglik = 0.5 * (slogw - dn * (log(2 * M_PI) + 1 - log(dn) + log(rss)));
    f->r2 = 1 - rss / tss;
    double dfint = stats_design_has_intercept(d) ? 1 : 0;
    f->r2adj = 1 - (1 - f->r2) * ((dn - dfint) / f->df);
    rc = STATS_LM_OK;
done:
    free(A);
    free(Rinv);
    free(xty);
    if (rc) {
        if (rc == STATS_LM_E_NOMEM)
            fail(err, rc, lm_messages[rc]);
        stats_lm_free(f);
        return rc;
    }
    *out = f;
    return STATS_LM_OK;
}

const stats_design *stats_lm_design(const stats_lm_fit *fit) { return fit->d; }
size_t stats_lm_n(const stats_lm_fit *fit) { return fit->n; }
size_t stats_lm_p(const stats_lm_fit *fit) { return fit->p; }
const double *stats_lm_beta(const stats_lm_fit *fit) { return fit->beta; }
const double *stats_lm_vcov(const stats_lm_fit *fit) { return fit->vcov; }
double stats_lm_se(const stats_lm_fit *fit, size_t j) { return j < fit->p ? sqrt(fit->vcov[j * fit->p + j]) : NAN; }
double stats_lm_sigma(const stats_lm_fit *fit) { return fit->sigma; }
double stats_lm_df_resid(const stats_lm_fit *fit) { return fit->df; }
double stats_lm_loglik(const stats_lm_fit *fit) { return fit->loglik; }
size_t stats_lm_npar(const stats_lm_fit *fit) { return fit->p + 1; }
double stats_lm_aic(const stats_lm_fit *fit) { return -2 * fit->loglik + 2 * (double)(fit->p + 1); }
double stats_lm_bic(const stats_lm_fit *fit) { return -2 * fit->loglik + log((double)fit->n) * (double)(fit->p + 1); }
double stats_lm_r2(const stats_lm_fit *fit) { return fit->r2; }
double stats_lm_r2_adjusted(const stats_lm_fit *fit) { return fit->r2adj; }
const double *stats_lm_fitted(const stats_lm_fit *fit) { return fit->fitted; }
const double *stats_lm_residuals(const stats_lm_fit *fit) { return fit->resid; }
