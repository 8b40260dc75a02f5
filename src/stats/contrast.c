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

struct contrast_set {
    size_t nlevels, npairs;
    contrast_row *emm, *pair, *tukey;
    char **labels; /* nlevels + npairs strings */
};

static const char *const contrast_messages[CONTRAST_STATUS_COUNT] = {
    [CONTRAST_OK] = "ok",
    [CONTRAST_E_ARG] = "invalid argument (NULL, fewer than two levels, bad confidence level, non-finite)",
    [CONTRAST_E_NOMEM] = "out of memory",
    [CONTRAST_E_DF] = "the degrees-of-freedom callback failed or returned a non-positive df",
    [CONTRAST_E_SINGULAR] = "an estimate has zero or negative variance",
    [CONTRAST_E_TUKEY] = "studentized range distribution failed",
};

const char *contrast_strerror(int status)
{
    if (status < 0 || status >= CONTRAST_STATUS_COUNT || !contrast_messages[status])
        return "unknown status";
    return contrast_messages[status];
}

void contrast_set_free(contrast_set *s)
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
    free(s);
}

size_t contrast_nlevels(const contrast_set *s) { return s ? s->nlevels : 0; }
size_t contrast_npairs(const contrast_set *s) { return s ? s->npairs : 0; }

const contrast_row *contrast_emmean(const contrast_set *s, size_t i)
{
    return s && i < s->nlevels ? &s->emm[i] : NULL;
}

const contrast_row *contrast_pair(const contrast_set *s, size_t k)
{
    return s && k < s->npairs ? &s->pair[k] : NULL;
}

const contrast_row *contrast_pair_tukey(const contrast_set *s, size_t k)
{
    return s && k < s->npairs ? &s->tukey[k] : NULL;
}

int contrast_fixed_df(void *ctx, const double *l, double *df)
{
    (void)l;
    if (!ctx || !df)
        return CONTRAST_E_ARG;
    *df = *(const double *)ctx;
    return CONTRAST_OK;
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
static int estimate(const contrast_input *in, const double *l, contrast_row *r)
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
        return CONTRAST_E_SINGULAR;
    double df;
    if (in->df(in->df_ctx, l, &df) || !(df > 0.0))
        return CONTRAST_E_DF;
    r->estimate = est;
    r->se = sqrt(var);
    r->df = df;
    r->t = est / r->se;
    r->p = ddf_pvalue_t(r->t, df);
    double crit = ddf_qt(0.5 + 0.5 * in->conf_level, df);
    r->lower = est - crit * r->se;
    r->upper = est + crit * r->se;
    return CONTRAST_OK;
}

static int all_finite(size_t n, const double *a)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return 0;
    return 1;
}

int contrast_compute(const contrast_input *in, contrast_set **out)
{
    if (!out)
        return CONTRAST_E_ARG;
    *out = NULL;
    if (!in || in->nlevels < 2 || in->p == 0 || !in->grid || !in->levels || !in->beta || !in->vcov || !in->df ||
        !(in->conf_level > 0.0 && in->conf_level < 1.0))
        return CONTRAST_E_ARG;
    const size_t nl = in->nlevels, p = in->p, np = nl * (nl - 1) / 2;
    if (!all_finite(nl * p, in->grid) || !all_finite(p, in->beta) || !all_finite(p * p, in->vcov))
        return CONTRAST_E_ARG;
    for (size_t i = 0; i < nl; i++)
        if (!in->levels[i])
            return CONTRAST_E_ARG;
    contrast_set *s = calloc(1, sizeof *s);
    double *d = malloc(p * sizeof *d);
    int rc = CONTRAST_E_NOMEM;
    if (!s || !d)
        goto done;
    s->nlevels = nl;
    s->npairs = np;
    s->emm = calloc(nl, sizeof *s->emm);
    s->pair = calloc(np, sizeof *s->pair);
    s->tukey = calloc(np, sizeof *s->tukey);
    s->labels = calloc(nl + np, sizeof *s->labels);
    if (!s->emm || !s->pair || !s->tukey || !s->labels)
        goto done;
    for (size_t i = 0; i < nl; i++) {
        if (!(s->labels[i] = dupstr(in->levels[i]))) {
            rc = CONTRAST_E_NOMEM;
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
            rc = CONTRAST_E_NOMEM;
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
            contrast_row *t = &s->tukey[k];
            *t = s->pair[k];
            double q;
            rc = CONTRAST_E_TUKEY;
            if (ptukey_upper(fabs(t->t) * M_SQRT2, (double)nl, t->df, &t->p))
                goto done;
            if (ptukey_quantile(in->conf_level, (double)nl, t->df, &q))
                goto done;
            t->lower = t->estimate - q / M_SQRT2 * t->se;
            t->upper = t->estimate + q / M_SQRT2 * t->se;
        }
    rc = CONTRAST_OK;
done:
    free(d);
    if (rc) {
        contrast_set_free(s);
        return rc;
    }
    *out = s;
    return CONTRAST_OK;
}
