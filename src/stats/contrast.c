/* contrast.c - emmeans-style marginal means and pairwise contrasts, unadjusted and Tukey
 * (MODEL.md section 9; emmeans 1.8 with adjust = "tukey"; contract in contrast.h).
 *
 * The df of each estimate comes from the caller's callback, so the same code gives
 * Satterthwaite, Kenward-Roger or containment results; t and F tails and t quantiles come
 * from ddf.c, the studentized range from ptukey.c.
 */
#include "stats/contrast.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stats/ddf.h"
#include "stats/ptukey.h"

/* Secant steps of the Tukey quantile from a nearby df before falling back to the search. */
#define STATS_CONTRAST_TUKEY_SECANT_STEPS 8
/* A first step from a nearby df's quantile, with that df's slope dq/dp, of at most this
 * (relative) is taken as the quantile: its error is the step times the slope's relative error
 * (about 1e-6, the slope being a secant over stats_ptukey_cdf values good to 1e-12) plus the step
 * squared, below 1e-13 relative, far inside the 1e-11 to which the secant converges. */
#define STATS_CONTRAST_TUKEY_ACCEPT_STEP 1e-7

struct stats_contrast_set {
    size_t nlevels, npairs;
    stats_contrast_adjust adjust;
    stats_contrast_row *emm, *pair, *tukey, *adj;
    char **labels; /* nlevels + npairs strings */
};

static const char *const contrast_messages[STATS_CONTRAST_STATUS_COUNT] = {
    [STATS_CONTRAST_OK] = "ok",
    [STATS_CONTRAST_E_ARG] = "invalid argument (NULL, fewer than two levels, bad confidence level, non-finite)",
    [STATS_CONTRAST_E_NOMEM] = "out of memory",
    [STATS_CONTRAST_E_DF] = "the degrees-of-freedom callback failed or returned a non-positive df",
    [STATS_CONTRAST_E_SINGULAR] = "an estimate has zero or negative variance",
    [STATS_CONTRAST_E_TUKEY] = "studentized range distribution failed",
};

const char *stats_contrast_strerror(int status)
{
    if (status < 0 || status >= STATS_CONTRAST_STATUS_COUNT || !contrast_messages[status])
        return "unknown status";
    return contrast_messages[status];
}

void stats_contrast_set_free(stats_contrast_set *s)
{
    if (!s)
        return;
    if (s->labels)
        for (size_t i = 0; i < s->nlevels + s->npairs; i++)
            free(s->labels[i]);
    free(s->labels);
    free(s->emm);
    free(s->pair);
    free(s->tukey);
    free(s->adj);
    free(s);
}

size_t stats_contrast_nlevels(const stats_contrast_set *s) { return s ? s->nlevels : 0; }
size_t stats_contrast_npairs(const stats_contrast_set *s) { return s ? s->npairs : 0; }

const stats_contrast_row *stats_contrast_emmean(const stats_contrast_set *s, size_t i)
{
    return s && i < s->nlevels ? &s->emm[i] : NULL;
}

const stats_contrast_row *stats_contrast_pair(const stats_contrast_set *s, size_t k)
{
    return s && k < s->npairs ? &s->pair[k] : NULL;
}

const stats_contrast_row *stats_contrast_pair_tukey(const stats_contrast_set *s, size_t k)
{
    return s && k < s->npairs ? &s->tukey[k] : NULL;
}

const stats_contrast_row *stats_contrast_pair_adjusted(const stats_contrast_set *s, size_t k)
{
    if (!s || k >= s->npairs)
        return NULL;
    return s->adjust == STATS_CONTRAST_ADJUST_TUKEY ? &s->tukey[k] : s->adjust == STATS_CONTRAST_ADJUST_NONE ? &s->pair[k] : &s->adj[k];
}

static const char *const adjust_names[STATS_CONTRAST_ADJUST_COUNT] = {"tukey", "bonferroni", "holm", "sidak", "none"};

const char *stats_contrast_adjust_name(stats_contrast_adjust a)
{
    return (unsigned)a < STATS_CONTRAST_ADJUST_COUNT ? adjust_names[a] : NULL;
}

int stats_contrast_adjust_parse(const char *s, stats_contrast_adjust *a)
{
    for (int i = 0; s && i < STATS_CONTRAST_ADJUST_COUNT; i++)
        if (strcmp(s, adjust_names[i]) == 0) {
            *a = (stats_contrast_adjust)i;
            return 0;
        }
    return -1;
}

/* qtukey(level, nmeans, df) from q0, a quantile at a nearby df, by secant steps on ptukey
 * (the contrasts of one factor have nearby df, so a few steps suffice); *dqdp carries the
 * slope between calls.  Falls back to the bracketing search. */
static double tukey_quantile(double level, double nmeans, double df, double q0, double *dqdp)
{
    double q = NAN;
    if (isfinite(q0) && q0 > 0) {
        double a = q0, fa, fb;
        int ok = stats_ptukey_cdf(a, nmeans, df, &fa) == STATS_PTUKEY_OK;
        fa -= level;
        double b = isfinite(*dqdp) ? a - fa * *dqdp : a * (1 + 1e-4);
        if (ok && isfinite(*dqdp) && fabs(b - a) <= STATS_CONTRAST_TUKEY_ACCEPT_STEP * b)
            return b;
        if (b == a)
            b = a * (1 + 1e-9);
        ok = ok && b > 0 && stats_ptukey_cdf(b, nmeans, df, &fb) == STATS_PTUKEY_OK;
        fb -= level;
        for (int it = 0; ok && it < STATS_CONTRAST_TUKEY_SECANT_STEPS && fb != fa; it++) {
            /* stats_ptukey_cdf is good to about 1e-12, so q is good to about 1e-11: stop there. */
            if (fabs(b - a) <= 1e-10 * b || fabs(fb) <= 1e-13) {
                *dqdp = (b - a) / (fb - fa);
                return b;
            }
            double c = b - fb * (b - a) / (fb - fa);
            *dqdp = (b - a) / (fb - fa);
            a = b;
            fa = fb;
            b = c;
            ok = b > 0 && stats_ptukey_cdf(b, nmeans, df, &fb) == STATS_PTUKEY_OK;
            fb -= level;
        }
    }
    return stats_ptukey_quantile(level, nmeans, df, &q) == STATS_PTUKEY_OK ? q : NAN;
}

typedef struct pval_ix {
    double p;
    size_t k;
} pval_ix;

static int by_p(const void *x, const void *y)
{
    const pval_ix *a = x, *b = y;
    return a->p < b->p ? -1 : a->p > b->p ? 1 : (a->k > b->k) - (a->k < b->k);
}

/* Bonferroni, Holm or Sidak rows from the unadjusted ones (R's p.adjust, emmeans' limits). */
static int adjust_rows(stats_contrast_set *s, double level)
{
    size_t m = s->npairs;
    double dm = (double)m;
    for (size_t k = 0; k < m; k++) {
        stats_contrast_row *a = &s->adj[k];
        *a = s->pair[k];
        double crit;
        if (s->adjust == STATS_CONTRAST_ADJUST_SIDAK) {
            a->p = -expm1(dm * log1p(-a->p));
            crit = stats_ddf_qt(0.5 + 0.5 * pow(level, 1.0 / dm), a->df);
        } else {
            a->p = fmin(1.0, a->p * dm);
            crit = stats_ddf_qt(1.0 - 0.5 * (1.0 - level) / dm, a->df);
        }
        a->lower = a->estimate - crit * a->se;
        a->upper = a->estimate + crit * a->se;
    }
    if (s->adjust == STATS_CONTRAST_ADJUST_HOLM) {
        pval_ix *o = malloc((m ? m : 1) * sizeof *o);
        if (!o)
            return STATS_CONTRAST_E_NOMEM;
        for (size_t k = 0; k < m; k++)
            o[k] = (pval_ix){s->pair[k].p, k};
        qsort(o, m, sizeof *o, by_p);
        double run = 0;
        for (size_t i = 0; i < m; i++) {
            double v = fmin(1.0, (dm - (double)i) * o[i].p);
            run = fmax(run, v);
            s->adj[o[i].k].p = run;
        }
        free(o);
    }
    return STATS_CONTRAST_OK;
}

int stats_contrast_fixed_df(void *ctx, const double *l, double *df)
{
    (void)l;
    if (!ctx || !df)
        return STATS_CONTRAST_E_ARG;
    *df = *(const double *)ctx;
    return STATS_CONTRAST_OK;
}

static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* estimate, SE, df, t-based CI, t and p of l'beta. */
static int estimate(const stats_contrast_input *in, const double *l, stats_contrast_row *r)
{
    const size_t p = in->p;
    double est = 0.0, var = 0.0;
    for (size_t i = 0; i < p; i++) {
        est += l[i] * in->beta[i];
        double s = 0.0;
        for (size_t j = 0; j < p; j++)
            s += in->vcov[i * p + j] * l[j];
        var += l[i] * s;
    }
    if (!(var > 0.0) || !isfinite(var))
        return STATS_CONTRAST_E_SINGULAR;
    double df;
    if (in->df(in->df_ctx, l, &df) || !(df > 0.0))
        return STATS_CONTRAST_E_DF;
    r->estimate = est;
    r->se = sqrt(var);
    r->df = df;
    r->t = est / r->se;
    r->p = stats_ddf_pvalue_t(r->t, df);
    double crit = stats_ddf_qt(0.5 + 0.5 * in->conf_level, df);
    r->lower = est - crit * r->se;
    r->upper = est + crit * r->se;
    return STATS_CONTRAST_OK;
}

static int all_finite(size_t n, const double *a)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return 0;
    return 1;
}

int stats_contrast_compute(const stats_contrast_input *in, stats_contrast_set **out)
{
    if (!out)
        return STATS_CONTRAST_E_ARG;
    *out = NULL;
    if (!in || in->nlevels < 2 || in->p == 0 || !in->grid || !in->levels || !in->beta || !in->vcov || !in->df ||
        !(in->conf_level > 0.0 && in->conf_level < 1.0) || (unsigned)in->adjust >= STATS_CONTRAST_ADJUST_COUNT)
        return STATS_CONTRAST_E_ARG;
    const size_t nl = in->nlevels, p = in->p, np = nl * (nl - 1) / 2;
    if (!all_finite(nl * p, in->grid) || !all_finite(p, in->beta) || !all_finite(p * p, in->vcov))
        return STATS_CONTRAST_E_ARG;
    for (size_t i = 0; i < nl; i++)
        if (!in->levels[i])
            return STATS_CONTRAST_E_ARG;
    stats_contrast_set *s = calloc(1, sizeof *s);
    double *d = malloc(p * sizeof *d), *qcache = malloc((np ? np : 1) * sizeof *qcache), dqdp = NAN;
    int rc = STATS_CONTRAST_E_NOMEM;
    if (!s || !d || !qcache)
        goto done;
    s->nlevels = nl;
    s->npairs = np;
    s->adjust = in->adjust;
    s->emm = calloc(nl, sizeof *s->emm);
    s->pair = calloc(np, sizeof *s->pair);
    s->tukey = calloc(np, sizeof *s->tukey);
    s->adj = calloc(np, sizeof *s->adj);
    s->labels = calloc(nl + np, sizeof *s->labels);
    if (!s->emm || !s->pair || !s->tukey || !s->adj || !s->labels)
        goto done;
    for (size_t i = 0; i < nl; i++) {
        if (!(s->labels[i] = dupstr(in->levels[i]))) {
            rc = STATS_CONTRAST_E_NOMEM;
            goto done;
        }
        if ((rc = estimate(in, in->grid + i * p, &s->emm[i])))
            goto done;
        s->emm[i].label = s->labels[i];
    }
    size_t k = 0;
    for (size_t i = 0; i < nl; i++)
        for (size_t j = i + 1; j < nl; j++, k++) {
            size_t len = strlen(in->levels[i]) + strlen(in->levels[j]) + 4;
            char *lab = malloc(len);
            rc = STATS_CONTRAST_E_NOMEM;
            if (!lab)
                goto done;
            snprintf(lab, len, "%s - %s", in->levels[i], in->levels[j]);
            s->labels[nl + k] = lab;
            for (size_t c = 0; c < p; c++)
                d[c] = in->grid[i * p + c] - in->grid[j * p + c];
            if ((rc = estimate(in, d, &s->pair[k])))
                goto done;
            s->pair[k].label = lab;
            /* Tukey: the same estimate, p and CI from the studentized range of nl means. */
            stats_contrast_row *t = &s->tukey[k];
            *t = s->pair[k];
            rc = STATS_CONTRAST_E_TUKEY;
            if (stats_ptukey_upper(fabs(t->t) * M_SQRT2, (double)nl, t->df, &t->p))
                goto done;
            /* The quantile starts from the one of the nearest df already found (the first
             * from infinite df, which needs only the inner integral). */
            double start = NAN, best = INFINITY;
            if (k == 0 && stats_ptukey_quantile(in->conf_level, (double)nl, INFINITY, &start) != STATS_PTUKEY_OK)
                start = NAN;
            for (size_t h = 0; h < k; h++)
                if (fabs(s->tukey[h].df - t->df) < best) {
                    best = fabs(s->tukey[h].df - t->df);
                    start = qcache[h];
                }
            double q = tukey_quantile(in->conf_level, (double)nl, t->df, start, &dqdp);
            if (!isfinite(q))
                goto done;
            qcache[k] = q;
            t->lower = t->estimate - q / M_SQRT2 * t->se;
            t->upper = t->estimate + q / M_SQRT2 * t->se;
        }
    if (in->adjust != STATS_CONTRAST_ADJUST_TUKEY && in->adjust != STATS_CONTRAST_ADJUST_NONE && (rc = adjust_rows(s, in->conf_level)))
        goto done;
    rc = STATS_CONTRAST_OK;
done:
    free(d);
    free(qcache);
    if (rc) {
        stats_contrast_set_free(s);
        return rc;
    }
    *out = s;
    return STATS_CONTRAST_OK;
}
