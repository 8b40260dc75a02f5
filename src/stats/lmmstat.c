/* lmmstat.c - R^2, ICC, Wald intervals and the likelihood-ratio test of fitted mixed models
 * (lmmstat.h; MODEL.md section 9).  Uses only lmm.h's public accessors. */
#include "stats/lmmstat.h"
#include "stats/bigmem.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multimin.h>

/* Mean over the rows of z_i' Sigma z_i for random-effects term r. */
static double term_variance(const stats_lmm_fit *fit, size_t r)
{
    size_t n = stats_lmm_n(fit), k = stats_lmm_re_k(fit, r);
    const double *Z = stats_lmm_re_Z(fit, r), *S = stats_lmm_re_sigma(fit, r);
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        const double *z = Z + i * k;
        double q = 0;
        for (size_t a = 0; a < k; a++)
            for (size_t b = 0; b < k; b++)
                q += z[a] * S[a * k + b] * z[b];
        s += q;
    }
    return s / (double)n;
}

int stats_lmmstat_r2_compute(const stats_lmm_fit *fit, stats_lmmstat_r2 *out)
{
    if (!fit || !out)
        return STATS_LMM_E_ARG;
    size_t n = stats_lmm_n(fit), p = stats_lmm_p(fit);
    const double *X = stats_lmm_X(fit), *beta = stats_lmm_beta(fit);
    double *eta = stats_bigmem_alloc((n ? n : 1) * sizeof *eta);
    if (!eta)
        return STATS_LMM_E_NOMEM;
    double mean = 0;
    for (size_t i = 0; i < n; i++) {
        double e = 0;
        for (size_t j = 0; j < p; j++)
            e += X[i * p + j] * beta[j];
        eta[i] = e;
        mean += e;
    }
    mean /= (double)n;
    double ss = 0;
    for (size_t i = 0; i < n; i++)
        ss += (eta[i] - mean) * (eta[i] - mean);
    free(eta);
    double vf = n > 1 ? ss / (double)(n - 1) : 0, vr = 0, ve = stats_lmm_sigma2(fit);
    for (size_t r = 0; r < stats_lmm_nre(fit); r++)
        vr += term_variance(fit, r);
    double tot = vf + vr + ve;
    *out = (stats_lmmstat_r2){.marginal = vf / tot, .conditional = (vf + vr) / tot, .var_fixed = vf, .var_random = vr,
                        .var_resid = ve};
    return STATS_LMM_OK;
}

int stats_lmmstat_icc(const stats_lmm_fit *fit, size_t g, double *icc)
{
    if (!fit || !icc || g >= stats_lmm_ngroupfactors(fit))
        return STATS_LMM_E_ARG;
    const char *name = stats_lmm_groupfactor_name(fit, g);
    double vg = 0, vr = 0;
    for (size_t r = 0; r < stats_lmm_nre(fit); r++) {
        double v = term_variance(fit, r);
        vr += v;
        if (strcmp(name, stats_lmm_re_group(fit, r)) == 0)
            vg += v;
    }
    *icc = vg / (vr + stats_lmm_sigma2(fit));
    return STATS_LMM_OK;
}

int stats_lmmstat_fitted(const stats_lmm_fit *fit, double *fixed, double *fitted)
{
    if (!fit)
        return STATS_LMM_E_ARG;
    size_t n = stats_lmm_n(fit), p = stats_lmm_p(fit);
    const double *X = stats_lmm_X(fit), *beta = stats_lmm_beta(fit);
    for (size_t i = 0; i < n; i++) {
        double e = 0;
        for (size_t j = 0; j < p; j++)
            e += X[i * p + j] * beta[j];
        double c = e;
        for (size_t r = 0; fitted && r < stats_lmm_nre(fit); r++) {
            size_t k = stats_lmm_re_k(fit, r), l = stats_lmm_re_index(fit, r)[i];
            const double *z = stats_lmm_re_Z(fit, r) + i * k;
            for (size_t j = 0; j < k; j++) {
                double b = 0;
                if (stats_lmm_ranef(fit, r, l, j, &b, NULL))
                    return STATS_LMM_E_ARG;
                c += z[j] * b;
            }
        }
        if (fixed)
            fixed[i] = e;
        if (fitted)
            fitted[i] = c;
    }
    return STATS_LMM_OK;
}

void stats_lmmstat_wald(double estimate, double se, double level, double *lower, double *upper)
{
    double z = gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * level);
    *lower = estimate - z * se;
    *upper = estimate + z * se;
}

int stats_lmmstat_lrt(double dev0, size_t npar0, double dev1, size_t npar1, double *chisq, double *df, double *p)
{
    if (npar1 <= npar0 || !chisq || !df || !p || !isfinite(dev0) || !isfinite(dev1))
        return STATS_LMM_E_ARG;
    double c = dev0 - dev1;
    *chisq = c > 0 ? c : 0;
    *df = (double)(npar1 - npar0);
    *p = gsl_cdf_chisq_Q(*chisq, *df);
    return STATS_LMM_OK;
}

/* ---- profile-likelihood intervals ---------------------------------------------------------- */

/* Relative size of the simplex at which the inner minimization stops, and its budget. */
#define STATS_LMMSTAT_NM_TOL 1e-10
#define STATS_LMMSTAT_NM_MAX_ITER 4000
/* Bisection steps of a limit, and expansions of its bracket. */
#define STATS_LMMSTAT_ROOT_STEPS 200
#define STATS_LMMSTAT_BRACKET_STEPS 60

typedef enum pkind { PK_SD, PK_COR, PK_SIGMA } pkind;

/* The problem: the ML fit, the parameter held fixed (a varpar index, or a fixed effect). */
typedef struct profile {
    const stats_lmm_fit *fit;
    size_t ntheta, nvp, p;
    pkind *kind;        /* nvp kinds of the sd/cor/sigma vector */
    size_t *term_of;    /* term of each of the first ntheta entries */
    double *hat;        /* the ML estimates, sd/cor/sigma scale (nvp) */
    double *theta_hat;  /* ntheta */
    double dev_min;
    /* inner problem */
    int fixed_beta;     /* 1: profile beta[which] over theta; 0: profile sdcor[which] */
    size_t which;
    double value;
    double *vp, *theta; /* scratch */
    double *Sg, *Lc;    /* k x k scratch */
    size_t kmax;
} profile;

/* sd/cor/sigma vector -> (theta, sigma) in pr->theta and the last entry; 0 when valid. */
static int sdcor_to_theta(profile *pr, const double *s)
{
    size_t off = 0;
    double sigma = s[pr->ntheta];
    if (!(sigma > 0) || !isfinite(sigma))
        return -1;
    for (size_t r = 0; r < stats_lmm_nre(pr->fit); r++) {
        size_t k = stats_lmm_re_k(pr->fit, r);
        const double *sr = s + off;
        /* entries in column-major lower-triangle order: sd on the diagonal, cor below */
        double *S = pr->Sg, *L = pr->Lc;
        size_t idx = 0;
        double sd[STATS_LMM_MAX_TERM_COLUMNS];
        for (size_t j = 0; j < k; j++)
            for (size_t i = j; i < k; i++, idx++)
                if (i == j)
                    sd[i] = sr[idx];
        idx = 0;
        for (size_t j = 0; j < k; j++)
            for (size_t i = j; i < k; i++, idx++) {
                double v = i == j ? sd[i] * sd[i] : sr[idx] * sd[i] * sd[j];
                S[i * k + j] = S[j * k + i] = v / (sigma * sigma);
            }
        /* Cholesky S = L L' allowing zero pivots (an SD of 0 gives a zero column) */
        for (size_t j = 0; j < k; j++) {
            double d = S[j * k + j];
            for (size_t m = 0; m < j; m++)
                d -= L[j * k + m] * L[j * k + m];
            double scale = S[j * k + j] > 0 ? S[j * k + j] : 1;
            if (d < -1e-12 * scale)
                return -1;
            double ljj = d > 0 ? sqrt(d) : 0;
            L[j * k + j] = ljj;
            for (size_t i = j + 1; i < k; i++) {
                double v = S[i * k + j];
                for (size_t m = 0; m < j; m++)
                    v -= L[i * k + m] * L[j * k + m];
                if (ljj > 0)
                    L[i * k + j] = v / ljj;
                else if (fabs(v) > 1e-12 * sqrt(scale * (S[i * k + i] > 0 ? S[i * k + i] : 1)))
                    return -1;
                else
                    L[i * k + j] = 0;
            }
        }
        idx = 0;
        for (size_t j = 0; j < k; j++)
            for (size_t i = j; i < k; i++, idx++)
                pr->theta[off + idx] = L[i * k + j];
        off += k * (k + 1) / 2;
    }
    pr->theta[pr->ntheta] = sigma;
    return 0;
}

/* Free parameter u -> its sd/cor/sigma value. */
static double from_free(pkind k, double u) { return k == PK_COR ? tanh(u) : exp(u); }
static double to_free(pkind k, double v)
{
    if (k == PK_COR)
        return atanh(fmax(-1 + 1e-12, fmin(1 - 1e-12, v)));
    return log(fmax(v, 1e-300));
}

/* The objective of the inner minimization at free vector u (GSL callback). */
static double inner_f(const gsl_vector *u, void *ctx)
{
    profile *pr = ctx;
    double dev;
    if (pr->fixed_beta) {
        for (size_t i = 0; i < pr->ntheta; i++) {
            double v = gsl_vector_get(u, i);
            pr->theta[i] = stats_lmm_theta_lower(pr->fit, i) == 0 ? fabs(v) : v;
        }
        if (stats_lmm_profile_fixed_at(pr->fit, pr->theta, pr->which, pr->value, &dev))
            return HUGE_VAL;
        return dev;
    }
    size_t m = 0;
    for (size_t i = 0; i < pr->nvp; i++)
        pr->vp[i] = i == pr->which ? pr->value : from_free(pr->kind[i], gsl_vector_get(u, m++));
    if (sdcor_to_theta(pr, pr->vp) || stats_lmm_devfun_varpar(pr->fit, pr->theta, &dev) || !isfinite(dev))
        return HUGE_VAL;
    return dev;
}

/* Minimizes inner_f from start (updated to the minimizer, n values); the minimum in *fmin. */
static int inner_min(profile *pr, double *start, size_t n, double *fmin)
{
    gsl_multimin_function fn = {.f = inner_f, .n = n, .params = pr};
    gsl_vector *x = gsl_vector_alloc(n), *step = gsl_vector_alloc(n);
    gsl_multimin_fminimizer *mz = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, n);
    if (!x || !step || !mz) {
        gsl_vector_free(x);
        gsl_vector_free(step);
        gsl_multimin_fminimizer_free(mz);
        return STATS_LMM_E_NOMEM;
    }
    double best = HUGE_VAL;
    /* two rounds: a restart from the first minimizer guards against a collapsed simplex */
    for (int round = 0; round < 2; round++) {
        for (size_t i = 0; i < n; i++) {
            gsl_vector_set(x, i, start[i]);
            gsl_vector_set(step, i, round ? 0.02 * (fabs(start[i]) + 0.05) : 0.1 * (fabs(start[i]) + 0.1));
        }
        gsl_multimin_fminimizer_set(mz, &fn, x, step);
        for (int it = 0; it < STATS_LMMSTAT_NM_MAX_ITER; it++) {
            if (gsl_multimin_fminimizer_iterate(mz))
                break;
            if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(mz), STATS_LMMSTAT_NM_TOL) == GSL_SUCCESS)
                break;
        }
        if (mz->fval < best) {
            best = mz->fval;
            for (size_t i = 0; i < n; i++)
                start[i] = gsl_vector_get(mz->x, i);
        }
    }
    gsl_vector_free(x);
    gsl_vector_free(step);
    gsl_multimin_fminimizer_free(mz);
    *fmin = best;
    return isfinite(best) ? STATS_LMM_OK : STATS_LMM_E_NUMERIC;
}

/* The profiled deviance minus the minimum minus crit at value v of the held parameter. */
static int excess(profile *pr, double v, double *start, size_t n, double crit, double *g)
{
    pr->value = v;
    double f;
    int rc = inner_min(pr, start, n, &f);
    if (rc)
        return rc;
    *g = f - pr->dev_min - crit;
    return STATS_LMM_OK;
}

/* One limit: from the estimate in direction dir (+1 / -1), the value where excess turns
 * positive; lo_bound / hi_bound are the parameter's limits (reported when not reached). */
static int one_limit(profile *pr, double est, double step, int dir, double bound, size_t n, const double *start0,
                     double crit, double *limit)
{
    double *start = malloc((n ? n : 1) * sizeof *start);
    if (!start)
        return STATS_LMM_E_NOMEM;
    memcpy(start, start0, n * sizeof *start);
    double a = est, b = est, gb = -crit;
    int rc = STATS_LMM_E_NO_CONVERGENCE;
    for (int k = 0; k < STATS_LMMSTAT_BRACKET_STEPS; k++) {
        double nb = est + dir * step * pow(1.6, k);
        int at_bound = isfinite(bound) && (dir > 0 ? nb >= bound : nb <= bound);
        if (at_bound)
            nb = bound - dir * 1e-9 * fmax(fabs(bound - est), 1e-12);
        int s = excess(pr, nb, start, n, crit, &gb);
        if (s) {
            rc = s;
            goto done;
        }
        if (gb > 0) {
            b = nb;
            rc = STATS_LMM_OK;
            break;
        }
        a = nb;
        if (at_bound) {
            *limit = bound;
            rc = STATS_LMM_OK;
            goto done;
        }
    }
    if (rc)
        goto done;
    /* bisection with the warm start of the last inside point */
    for (int k = 0; k < STATS_LMMSTAT_ROOT_STEPS && fabs(b - a) > 1e-9 * (fabs(a) + step); k++) {
        double m = 0.5 * (a + b), gm;
        if ((rc = excess(pr, m, start, n, crit, &gm)))
            goto done;
        if (gm > 0)
            b = m;
        else
            a = m;
    }
    *limit = 0.5 * (a + b);
done:
    free(start);
    return rc;
}

size_t stats_lmmstat_profile_count(const stats_lmm_fit *fit) { return fit ? stats_lmm_ntheta(fit) + 1 + stats_lmm_p(fit) : 0; }

int stats_lmmstat_profile_ci(const stats_lmm_fit *ml, double level, stats_lmmstat_ci *out)
{
    if (!ml || !out || stats_lmm_reml(ml) || !(level > 0 && level < 1))
        return STATS_LMM_E_ARG;
    profile pr = {.fit = ml, .ntheta = stats_lmm_ntheta(ml), .p = stats_lmm_p(ml)};
    pr.nvp = pr.ntheta + 1;
    for (size_t r = 0; r < stats_lmm_nre(ml); r++)
        if (stats_lmm_re_k(ml, r) > pr.kmax)
            pr.kmax = stats_lmm_re_k(ml, r);
    pr.kind = malloc(pr.nvp * sizeof *pr.kind);
    pr.hat = malloc(pr.nvp * sizeof *pr.hat);
    pr.vp = malloc(pr.nvp * sizeof *pr.vp);
    pr.theta = malloc(pr.nvp * sizeof *pr.theta);
    pr.theta_hat = malloc(pr.nvp * sizeof *pr.theta_hat);
    pr.Sg = malloc(pr.kmax * pr.kmax * sizeof *pr.Sg);
    pr.Lc = calloc(pr.kmax * pr.kmax, sizeof *pr.Lc);
    double *free0 = malloc(pr.nvp * sizeof *free0);
    int rc = STATS_LMM_E_NOMEM;
    if (!pr.kind || !pr.hat || !pr.vp || !pr.theta || !pr.theta_hat || !pr.Sg || !pr.Lc || !free0)
        goto done;
    /* the estimates on the sd/cor/sigma scale, in VarCorr order (residual last); a term
     * contributes k (k + 1) / 2 rows and is named by its grouping factor, as lme4 does */
    size_t term = 0, left = stats_lmm_nre(ml) ? stats_lmm_re_k(ml, 0) * (stats_lmm_re_k(ml, 0) + 1) / 2 : 0;
    for (size_t i = 0; i < pr.nvp; i++) {
        stats_lmm_varcorr_row row;
        if ((rc = stats_lmm_varcorr(ml, i, &row)))
            goto done;
        while (i < pr.ntheta && left == 0 && ++term < stats_lmm_nre(ml))
            left = stats_lmm_re_k(ml, term) * (stats_lmm_re_k(ml, term) + 1) / 2;
        const char *grp = i < pr.ntheta ? stats_lmm_re_group(ml, term) : row.grp;
        if (i < pr.ntheta)
            left--;
        pr.kind[i] = i == pr.ntheta ? PK_SIGMA : row.var2 ? PK_COR : PK_SD;
        pr.hat[i] = row.sdcor;
        stats_lmmstat_ci *c = &out[i];
        if (pr.kind[i] == PK_SIGMA)
            snprintf(c->term, sizeof c->term, "sigma");
        else if (pr.kind[i] == PK_COR)
            snprintf(c->term, sizeof c->term, "cor_%s.%s|%s", row.var2, row.var1, grp);
        else
            snprintf(c->term, sizeof c->term, "sd_%s|%s", row.var1, grp);
        c->estimate = row.sdcor;
    }
    memcpy(pr.theta_hat, stats_lmm_theta(ml), pr.ntheta * sizeof *pr.theta_hat);
    pr.dev_min = stats_lmm_criterion(ml);
    double z = gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * level), crit = z * z;
    /* variance parameters */
    pr.fixed_beta = 0;
    for (size_t k = 0; k < pr.nvp; k++) {
        pr.which = k;
        size_t m = 0;
        for (size_t i = 0; i < pr.nvp; i++)
            if (i != k)
                free0[m++] = to_free(pr.kind[i], pr.hat[i]);
        double est = pr.hat[k];
        double step = pr.kind[k] == PK_COR ? 0.05 : fmax(0.05 * est, 1e-3 * pr.hat[pr.ntheta]);
        double lo_b = pr.kind[k] == PK_COR ? -1 : 0, hi_b = pr.kind[k] == PK_COR ? 1 : HUGE_VAL;
        if ((rc = one_limit(&pr, est, step, -1, lo_b, m, free0, crit, &out[k].lower)))
            goto done;
        if ((rc = one_limit(&pr, est, step, 1, hi_b, m, free0, crit, &out[k].upper)))
            goto done;
    }
    /* fixed effects: beta_j held, theta free (sigma and the other betas in closed form) */
    pr.fixed_beta = 1;
    for (size_t j = 0; j < pr.p; j++) {
        stats_lmmstat_ci *c = &out[pr.nvp + j];
        snprintf(c->term, sizeof c->term, "%s", stats_lmm_fixef_name(ml, j));
        c->estimate = stats_lmm_beta(ml)[j];
        pr.which = j;
        double se = stats_lmm_se(ml, j);
        if ((rc = one_limit(&pr, c->estimate, 0.5 * se, -1, -HUGE_VAL, pr.ntheta, pr.theta_hat, crit, &c->lower)))
            goto done;
        if ((rc = one_limit(&pr, c->estimate, 0.5 * se, 1, HUGE_VAL, pr.ntheta, pr.theta_hat, crit, &c->upper)))
            goto done;
    }
    rc = STATS_LMM_OK;
done:
    free(pr.kind);
    free(pr.hat);
    free(pr.vp);
    free(pr.theta);
    free(pr.theta_hat);
    free(pr.Sg);
    free(pr.Lc);
    free(free0);
    return rc;
}

/* ---- residual diagnostics ---------------------------------------------------------------- */

typedef struct xy_pair {
    double x, y;
} xy_pair;

static int by_x(const void *a, const void *b)
{
    double u = ((const xy_pair *)a)->x, v = ((const xy_pair *)b)->x;
    return u < v ? -1 : u > v;
}

static int by_value(const void *a, const void *b)
{
    double u = *(const double *)a, v = *(const double *)b;
    return u < v ? -1 : u > v;
}

int stats_lmmstat_binned_residuals(const double *fitted, const double *resid, size_t n, size_t nbins, double *bx,
                             double *by, double *bsd, size_t *nout)
{
    if (!fitted || !resid || !bx || !by || !bsd || !nout || n < 2 || nbins == 0)
        return STATS_LMM_E_ARG;
    xy_pair *v = malloc(n * sizeof *v);
    if (!v)
        return STATS_LMM_E_NOMEM;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(fitted[i]) || !isfinite(resid[i])) {
            free(v);
            return STATS_LMM_E_ARG;
        }
        v[i] = (xy_pair){fitted[i], resid[i]};
    }
    qsort(v, n, sizeof *v, by_x);
    if (nbins > n)
        nbins = n;
    for (size_t b = 0; b < nbins; b++) {
        size_t lo = b * n / nbins, hi = (b + 1) * n / nbins, m = hi - lo;
        double sx = 0, sy = 0;
        for (size_t i = lo; i < hi; i++) {
            sx += v[i].x;
            sy += v[i].y;
        }
        double my = sy / (double)m, ss = 0;
        for (size_t i = lo; i < hi; i++)
            ss += (v[i].y - my) * (v[i].y - my);
        bx[b] = sx / (double)m;
        by[b] = my;
        bsd[b] = m > 1 ? sqrt(ss / (double)(m - 1)) : 0;
    }
    free(v);
    *nout = nbins;
    return STATS_LMM_OK;
}

int stats_lmmstat_qq(const double *resid, size_t n, size_t npts, double *theo, double *samp, size_t *nout)
{
    if (!resid || !theo || !samp || !nout || n < 2 || npts == 0)
        return STATS_LMM_E_ARG;
    double *s = malloc(n * sizeof *s), mean = 0, ss = 0;
    if (!s)
        return STATS_LMM_E_NOMEM;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(resid[i])) {
            free(s);
            return STATS_LMM_E_ARG;
        }
        s[i] = resid[i];
        mean += s[i];
    }
    mean /= (double)n;
    for (size_t i = 0; i < n; i++)
        ss += (s[i] - mean) * (s[i] - mean);
    double sd = sqrt(ss / (double)(n - 1));
    if (!(sd > 0)) {
        free(s);
        return STATS_LMM_E_ARG;
    }
    for (size_t i = 0; i < n; i++)
        s[i] = (s[i] - mean) / sd;
    qsort(s, n, sizeof *s, by_value);
    size_t m = npts < n ? npts : n;
    double a = m <= 10 ? 0.375 : 0.5;
    for (size_t i = 0; i < m; i++) {
        double p = ((double)(i + 1) - a) / ((double)m + 1 - 2 * a);
        theo[i] = gsl_cdf_ugaussian_Pinv(p);
        if (m == n) {
            samp[i] = s[i];
        } else {
            double h = (double)(n - 1) * p;
            size_t lo = (size_t)floor(h);
            double fr = h - (double)lo;
            samp[i] = lo + 1 < n ? s[lo] + fr * (s[lo + 1] - s[lo]) : s[n - 1];
        }
    }
    free(s);
    *nout = m;
    return STATS_LMM_OK;
}
