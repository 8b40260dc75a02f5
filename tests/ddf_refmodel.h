/* ddf_refmodel.h - test-side model records for test_ddf.c and test_contrast.c.
 *
 * Loads a dataset CSV and one model record of ../shared/data/stats/<stem>.ref.json, builds
 * the fixed-effects matrix X from the record's coefficient names (`(Intercept)`, numeric
 * columns, factor-level indicators such as `SexFemale`, products such as `recipeB:temp`) and
 * the random-effects terms from `varcorr.terms`, and supplies a plain dense implementation
 * of lmerTest's devfun_vp and vcov(beta) at varpar = (theta, sigma):
 *     V = sigma^2 (Z Lambda Lambda' Z' + I), beta = GLS estimate,
 *     dev_ML = log det V + r'V^-1 r + n log 2 pi,
 *     dev_REML = dev_ML + log det(X'V^-1X) - p log 2 pi,   vcov = (X'V^-1X)^-1.
 * V is factored per level of the grouping factor when all terms share one factor, else as
 * one dense matrix.  This is an implementation independent of the fitter (lmm.c) and of
 * ddf.c, so reproducing lmerTest/pbkrtest/emmeans numbers through it checks ddf.c alone.
 */
#ifndef PITCHLAB_DDF_REFMODEL_H
#define PITCHLAB_DDF_REFMODEL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "stats/ddf.h"
#include "testutil.h"

#define RM_MAXTERMS 4
#define RM_MAXCOLS 64

typedef struct rm_csv {
    size_t nrow, ncol;
    char **names;  /* ncol */
    char ***cells; /* nrow x ncol */
} rm_csv;

typedef struct refmodel {
    cJSON *root;
    const cJSON *rec;
    rm_csv csv;
    int reml;
    size_t n, p;
    double *x, *y;
    char *coef_names[RM_MAXCOLS];
    size_t nterms;
    stats_ddf_reterm terms[RM_MAXTERMS];
    size_t *level[RM_MAXTERMS];
    double *z[RM_MAXTERMS];
    double *sigma_t[RM_MAXTERMS];
    char group_name[RM_MAXTERMS][64];
    size_t ntheta;
    double varpar[16];
    double sigma2;
    double beta[RM_MAXCOLS], vcov[RM_MAXCOLS * RM_MAXCOLS];
    /* blocks of the dense reference */
    size_t nblocks;
    size_t *bstart, *bobs;
    double *chol_buf;
    size_t *chol_off;
} refmodel;

static inline char *rm_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)len + 1);
    if (buf && fread(buf, 1, (size_t)len, f) != (size_t)len) {
        free(buf);
        buf = NULL;
    }
    if (buf)
        buf[len] = 0;
    fclose(f);
    return buf;
}

static inline char **rm_split(char *line, size_t *count)
{
    size_t n = 1;
    for (char *c = line; *c; c++)
        n += *c == ',';
    char **out = malloc(n * sizeof *out);
    size_t i = 0;
    char *s = line;
    for (char *c = line;; c++) {
        if (*c == ',' || *c == 0) {
            int end = *c == 0;
            *c = 0;
            out[i++] = s;
            s = c + 1;
            if (end)
                break;
        }
    }
    *count = n;
    return out;
}

static inline int rm_csv_read(const char *path, rm_csv *csv)
{
    char *text = rm_slurp(path);
    if (!text)
        return -1;
    size_t lines = 0;
    for (char *c = text; *c; c++)
        lines += *c == '\n';
    char **rows = malloc((lines + 1) * sizeof *rows);
    size_t nr = 0;
    char *save = NULL;
    for (char *l = strtok_r(text, "\n", &save); l; l = strtok_r(NULL, "\n", &save))
        rows[nr++] = l;
    csv->names = rm_split(rows[0], &csv->ncol);
    csv->nrow = nr - 1;
    csv->cells = malloc(csv->nrow * sizeof *csv->cells);
    for (size_t r = 0; r < csv->nrow; r++) {
        size_t nc;
        csv->cells[r] = rm_split(rows[r + 1], &nc);
        if (nc != csv->ncol)
            return -1;
    }
    free(rows);
    /* text stays alive through the cells; kept as names[-] owner via names[0]. */
    return 0;
}

static inline long rm_col(const rm_csv *csv, const char *name)
{
    for (size_t c = 0; c < csv->ncol; c++)
        if (strcmp(csv->names[c], name) == 0)
            return (long)c;
    return -1;
}

static inline const cJSON *rm_get(const cJSON *o, const char *key)
{
    return cJSON_GetObjectItemCaseSensitive(o, key);
}

static inline double rm_num(const cJSON *o, const char *key)
{
    const cJSON *v = rm_get(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* Level index of a factor value, from columns.<name>.levels; -1 if not a factor level. */
static inline long rm_level(const refmodel *m, const char *factor, const char *value)
{
    const cJSON *cols = rm_get(m->root, "columns");
    const cJSON *c = rm_get(cols, factor);
    const cJSON *lv = rm_get(c, "levels");
    if (!cJSON_IsArray(lv))
        return -1;
    long i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, lv)
    {
        if (cJSON_IsString(e) && strcmp(e->valuestring, value) == 0)
            return i;
        i++;
    }
    return -1;
}

static inline int rm_is_factor(const refmodel *m, const char *name)
{
    const cJSON *c = rm_get(rm_get(m->root, "columns"), name);
    const cJSON *t = rm_get(c, "type");
    return cJSON_IsString(t) && strcmp(t->valuestring, "factor") == 0;
}

/* Value of one part of a coefficient name in row r: numeric column or factor indicator;
 * var receives the variable name.  Returns 0 on success. */
static inline int rm_part_value(const refmodel *m, const char *part, size_t r, double *val, char *var, size_t nvar)
{
    if (strcmp(part, "(Intercept)") == 0) {
        *val = 1.0;
        var[0] = 0;
        return 0;
    }
    long c = rm_col(&m->csv, part);
    if (c >= 0 && !rm_is_factor(m, part)) {
        *val = strtod(m->csv.cells[r][c], NULL);
        snprintf(var, nvar, "%s", part);
        return 0;
    }
    for (size_t k = 0; k < m->csv.ncol; k++) {
        const char *nm = m->csv.names[k];
        size_t ln = strlen(nm);
        if (strncmp(part, nm, ln) == 0 && rm_is_factor(m, nm) && rm_level(m, nm, part + ln) >= 0) {
            *val = strcmp(m->csv.cells[r][k], part + ln) == 0 ? 1.0 : 0.0;
            snprintf(var, nvar, "%s", nm);
            return 0;
        }
    }
    return -1;
}

/* The variables of a coefficient name, joined by ':' in name order, into buf. */
static inline int rm_coef_vars(const refmodel *m, const char *name, char *buf, size_t nbuf)
{
    char tmp[256];
    snprintf(tmp, sizeof tmp, "%s", name);
    buf[0] = 0;
    char *save = NULL;
    for (char *part = strtok_r(tmp, ":", &save); part; part = strtok_r(NULL, ":", &save)) {
        double v;
        char var[64];
        if (rm_part_value(m, part, 0, &v, var, sizeof var))
            return -1;
        if (!var[0])
            continue;
        if (buf[0])
            strncat(buf, ":", nbuf - strlen(buf) - 1);
        strncat(buf, var, nbuf - strlen(buf) - 1);
    }
    return 0;
}

static inline int rm_chol(size_t n, double *a)
{
    for (size_t j = 0; j < n; j++) {
        double s = a[j * n + j];
        for (size_t k = 0; k < j; k++)
            s -= a[j * n + k] * a[j * n + k];
        if (!(s > 0.0))
            return -1;
        a[j * n + j] = sqrt(s);
        for (size_t i = j + 1; i < n; i++) {
            double t = a[i * n + j];
            for (size_t k = 0; k < j; k++)
                t -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = t / a[j * n + j];
        }
    }
    return 0;
}

/* Solves L v = b in place (forward substitution with the lower factor). */
static inline void rm_fwd(size_t n, const double *l, double *b)
{
    for (size_t i = 0; i < n; i++) {
        double s = b[i];
        for (size_t k = 0; k < i; k++)
            s -= l[i * n + k] * b[k];
        b[i] = s / l[i * n + i];
    }
}

/* Inverse of a small SPD matrix through its Cholesky factor; returns log det. */
static inline int rm_spd_inverse(size_t p, const double *a, double *inv, double *logdet)
{
    double *l = malloc(p * p * sizeof *l);
    memcpy(l, a, p * p * sizeof *l);
    if (rm_chol(p, l)) {
        free(l);
        return -1;
    }
    double ld = 0.0;
    for (size_t i = 0; i < p; i++)
        ld += 2.0 * log(l[i * p + i]);
    double *e = malloc(p * sizeof *e);
    for (size_t c = 0; c < p; c++) {
        for (size_t i = 0; i < p; i++)
            e[i] = i == c ? 1.0 : 0.0;
        rm_fwd(p, l, e);
        for (size_t i = p; i-- > 0;) { /* back substitution with L' */
            double s = e[i];
            for (size_t k = i + 1; k < p; k++)
                s -= l[k * p + i] * e[k];
            e[i] = s / l[i * p + i];
        }
        for (size_t i = 0; i < p; i++)
            inv[i * p + c] = e[i];
    }
    free(e);
    free(l);
    if (logdet)
        *logdet = ld;
    return 0;
}

/* The dense reference: deviance (if dev), vcov (if vcov) and beta (if beta) at varpar. */
static inline int rm_eval(refmodel *m, const double *varpar, double *dev, double *vcov, double *beta)
{
    const size_t n = m->n, p = m->p;
    const double sig = varpar[m->ntheta], s2 = sig * sig;
    double lam[RM_MAXTERMS][16];
    size_t off = 0;
    for (size_t t = 0; t < m->nterms; t++) {
        size_t k = m->terms[t].k;
        memset(lam[t], 0, sizeof lam[t]);
        for (size_t j = 0; j < k; j++)
            for (size_t i = j; i < k; i++)
                lam[t][i * k + j] = varpar[off++];
    }
    double lamlam[RM_MAXTERMS][16]; /* Lambda Lambda' */
    for (size_t t = 0; t < m->nterms; t++) {
        size_t k = m->terms[t].k;
        for (size_t i = 0; i < k; i++)
            for (size_t j = 0; j < k; j++) {
                double s = 0.0;
                for (size_t c = 0; c < k; c++)
                    s += lam[t][i * k + c] * lam[t][j * k + c];
                lamlam[t][i * k + j] = s;
            }
    }
    double *xtvx = calloc(p * p, sizeof *xtvx), *xtvy = calloc(p, sizeof *xtvy);
    double logdet = 0.0;
    size_t nbmax = 0;
    for (size_t b = 0; b < m->nblocks; b++)
        if (m->bstart[b + 1] - m->bstart[b] > nbmax)
            nbmax = m->bstart[b + 1] - m->bstart[b];
    double *xv = malloc(nbmax * (p + 1) * sizeof *xv), *col = malloc(nbmax * sizeof *col);
    for (size_t b = 0; b < m->nblocks; b++) {
        const size_t *obs = m->bobs + m->bstart[b];
        size_t nb = m->bstart[b + 1] - m->bstart[b];
        double *v = m->chol_buf + m->chol_off[b];
        for (size_t i = 0; i < nb; i++)
            for (size_t j = 0; j <= i; j++) {
                double s = i == j ? 1.0 : 0.0;
                for (size_t t = 0; t < m->nterms; t++) {
                    const stats_ddf_reterm *rt = &m->terms[t];
                    if (rt->level[obs[i]] != rt->level[obs[j]])
                        continue;
                    size_t k = rt->k;
                    for (size_t a = 0; a < k; a++)
                        for (size_t c = 0; c < k; c++)
                            s += rt->z[obs[i] * k + a] * lamlam[t][a * k + c] * rt->z[obs[j] * k + c];
                }
                v[i * nb + j] = v[j * nb + i] = s2 * s;
            }
        if (rm_chol(nb, v))
            goto fail;
        for (size_t i = 0; i < nb; i++)
            logdet += 2.0 * log(v[i * nb + i]);
        /* whitened X and y: L^-1 [X y] */
        for (size_t c = 0; c <= p; c++) {
            for (size_t i = 0; i < nb; i++)
                col[i] = c < p ? m->x[obs[i] * p + c] : m->y[obs[i]];
            rm_fwd(nb, v, col);
            for (size_t i = 0; i < nb; i++)
                xv[i * (p + 1) + c] = col[i];
        }
        for (size_t i = 0; i < nb; i++)
            for (size_t a = 0; a < p; a++) {
                for (size_t c = 0; c < p; c++)
                    xtvx[a * p + c] += xv[i * (p + 1) + a] * xv[i * (p + 1) + c];
                xtvy[a] += xv[i * (p + 1) + a] * xv[i * (p + 1) + p];
            }
    }
    double *inv = malloc(p * p * sizeof *inv), ldx;
    if (rm_spd_inverse(p, xtvx, inv, &ldx)) {
        free(inv);
        goto fail;
    }
    double bt[RM_MAXCOLS];
    for (size_t a = 0; a < p; a++) {
        bt[a] = 0.0;
        for (size_t c = 0; c < p; c++)
            bt[a] += inv[a * p + c] * xtvy[c];
    }
    if (dev) {
        double rss = 0.0;
        for (size_t b = 0; b < m->nblocks; b++) {
            const size_t *obs = m->bobs + m->bstart[b];
            size_t nb = m->bstart[b + 1] - m->bstart[b];
            const double *v = m->chol_buf + m->chol_off[b];
            for (size_t i = 0; i < nb; i++) {
                double f = 0.0;
                for (size_t a = 0; a < p; a++)
                    f += m->x[obs[i] * p + a] * bt[a];
                col[i] = m->y[obs[i]] - f;
            }
            rm_fwd(nb, v, col);
            for (size_t i = 0; i < nb; i++)
                rss += col[i] * col[i];
        }
        double d = logdet + rss + (double)n * log(2.0 * M_PI);
        if (m->reml)
            d += ldx - (double)p * log(2.0 * M_PI);
        *dev = d;
    }
    if (vcov)
        memcpy(vcov, inv, p * p * sizeof *inv);
    if (beta)
        memcpy(beta, bt, p * sizeof *bt);
    free(inv);
    free(xtvx);
    free(xtvy);
    free(xv);
    free(col);
    return 0;
fail:
    free(xtvx);
    free(xtvy);
    free(xv);
    free(col);
    return -1;
}

static inline int rm_devfun(void *ctx, const double *varpar, double *dev)
{
    return rm_eval(ctx, varpar, dev, NULL, NULL);
}

static inline int rm_vcovfun(void *ctx, const double *varpar, double *vcov)
{
    return rm_eval(ctx, varpar, NULL, vcov, NULL);
}

static inline void rm_free(refmodel *m)
{
    if (!m)
        return;
    if (m->csv.names) {
        free(m->csv.names[0]); /* the CSV text buffer starts at the first header name */
        free(m->csv.names);
    }
    for (size_t r = 0; r < m->csv.nrow; r++)
        free(m->csv.cells[r]);
    free(m->csv.cells);
    free(m->x);
    free(m->y);
    for (size_t c = 0; c < m->p; c++)
        free(m->coef_names[c]);
    for (size_t t = 0; t < m->nterms; t++) {
        free(m->level[t]);
        free(m->z[t]);
        free(m->sigma_t[t]);
    }
    free(m->bstart);
    free(m->bobs);
    free(m->chol_buf);
    free(m->chol_off);
    cJSON_Delete(m->root);
    memset(m, 0, sizeof *m);
}

/* Loads record `id` of <stem>.ref.json with <stem>.csv from the shared data folder.
 * Returns 0, or -1 with a message on stderr. */
static inline int rm_load(refmodel *m, const char *stem, const char *id)
{
    memset(m, 0, sizeof *m);
    char path[1024], rel[256];
    snprintf(rel, sizeof rel, "data/stats/%s.ref.json", stem);
    if (!tu_shared_path(path, sizeof path, rel))
        return -1;
    char *text = rm_slurp(path);
    m->root = cJSON_Parse(text);
    free(text);
    if (!m->root)
        return -1;
    const cJSON *rec = NULL, *e;
    cJSON_ArrayForEach(e, rm_get(m->root, "models"))
    {
        const cJSON *idv = rm_get(e, "id");
        if (cJSON_IsString(idv) && strcmp(idv->valuestring, id) == 0)
            rec = e;
    }
    if (!rec)
        return -1;
    m->rec = rec;
    snprintf(rel, sizeof rel, "data/stats/%s.csv", stem);
    if (!tu_shared_path(path, sizeof path, rel) || rm_csv_read(path, &m->csv))
        return -1;
    m->reml = cJSON_IsTrue(rm_get(rec, "REML"));
    m->n = m->csv.nrow;
    /* response: left of '~' in the formula */
    char resp[64];
    sscanf(rm_get(rec, "formula")->valuestring, "%63s", resp);
    long yc = rm_col(&m->csv, resp);
    if (yc < 0)
        return -1;
    const cJSON *fixef = rm_get(rec, "fixef");
    m->p = (size_t)cJSON_GetArraySize(fixef);
    m->x = malloc(m->n * m->p * sizeof *m->x);
    m->y = malloc(m->n * sizeof *m->y);
    size_t j = 0;
    cJSON_ArrayForEach(e, fixef)
    {
        const char *name = rm_get(e, "term")->valuestring;
        m->coef_names[j] = strdup(name);
        for (size_t r = 0; r < m->n; r++) {
            char tmp[256];
            snprintf(tmp, sizeof tmp, "%s", name);
            double v = 1.0;
            char *save = NULL;
            for (char *part = strtok_r(tmp, ":", &save); part; part = strtok_r(NULL, ":", &save)) {
                double pv;
                char var[64];
                if (rm_part_value(m, part, r, &pv, var, sizeof var))
                    return -1;
                v *= pv;
            }
            m->x[r * m->p + j] = v;
        }
        j++;
    }
    for (size_t r = 0; r < m->n; r++)
        m->y[r] = strtod(m->csv.cells[r][yc], NULL);
    /* random terms */
    const cJSON *terms = rm_get(rm_get(rec, "varcorr"), "terms");
    size_t off = 0;
    cJSON_ArrayForEach(e, terms)
    {
        size_t t = m->nterms++;
        const char *g = rm_get(e, "group_factor")->valuestring;
        snprintf(m->group_name[t], sizeof m->group_name[t], "%s", g);
        long gc = rm_col(&m->csv, g);
        const cJSON *cols = rm_get(e, "columns");
        size_t k = (size_t)cJSON_GetArraySize(cols);
        const cJSON *levels = rm_get(rm_get(rm_get(m->root, "columns"), g), "levels");
        m->level[t] = malloc(m->n * sizeof(size_t));
        m->z[t] = malloc(m->n * k * sizeof(double));
        m->sigma_t[t] = malloc(k * k * sizeof(double));
        for (size_t r = 0; r < m->n; r++) {
            long lv = rm_level(m, g, m->csv.cells[r][gc]);
            if (gc < 0 || lv < 0)
                return -1;
            m->level[t][r] = (size_t)lv;
            for (size_t c = 0; c < k; c++) {
                const char *cn = cJSON_GetArrayItem(cols, (int)c)->valuestring;
                double v;
                char var[64];
                if (rm_part_value(m, cn, r, &v, var, sizeof var))
                    return -1;
                m->z[t][r * k + c] = v;
            }
        }
        const cJSON *cov = rm_get(e, "covariance");
        for (size_t a = 0; a < k; a++)
            for (size_t c = 0; c < k; c++)
                m->sigma_t[t][a * k + c] = cJSON_GetArrayItem(cJSON_GetArrayItem(cov, (int)a), (int)c)->valuedouble;
        m->terms[t].k = k;
        m->terms[t].ngroups = (size_t)cJSON_GetArraySize(levels);
        m->terms[t].level = m->level[t];
        m->terms[t].z = m->z[t];
        m->terms[t].sigma = m->sigma_t[t];
        off += k * (k + 1) / 2;
    }
    const cJSON *theta = rm_get(rec, "theta");
    m->ntheta = (size_t)cJSON_GetArraySize(theta);
    if (m->ntheta != off)
        return -1;
    for (size_t i = 0; i < m->ntheta; i++)
        m->varpar[i] = cJSON_GetArrayItem(theta, (int)i)->valuedouble;
    m->varpar[m->ntheta] = rm_num(rec, "sigma");
    m->sigma2 = rm_num(rec, "residual_variance");
    /* blocks: one per level when every term has the same grouping factor */
    int same = 1;
    for (size_t t = 1; t < m->nterms; t++)
        same &= strcmp(m->group_name[t], m->group_name[0]) == 0;
    m->nblocks = same ? m->terms[0].ngroups : 1;
    m->bstart = calloc(m->nblocks + 1, sizeof(size_t));
    m->bobs = malloc(m->n * sizeof(size_t));
    for (size_t r = 0; r < m->n; r++)
        m->bstart[(same ? m->level[0][r] : 0) + 1]++;
    for (size_t b = 0; b < m->nblocks; b++)
        m->bstart[b + 1] += m->bstart[b];
    size_t *fill = malloc(m->nblocks * sizeof *fill);
    memcpy(fill, m->bstart, m->nblocks * sizeof *fill);
    for (size_t r = 0; r < m->n; r++)
        m->bobs[fill[same ? m->level[0][r] : 0]++] = r;
    free(fill);
    m->chol_off = malloc(m->nblocks * sizeof(size_t));
    size_t tot = 0;
    for (size_t b = 0; b < m->nblocks; b++) {
        size_t nb = m->bstart[b + 1] - m->bstart[b];
        m->chol_off[b] = tot;
        tot += nb * nb;
    }
    m->chol_buf = malloc((tot ? tot : 1) * sizeof(double));
    if (rm_eval(m, m->varpar, NULL, m->vcov, m->beta))
        return -1;
    return 0;
}

/* The stats_ddf_model view of a loaded record. */
static inline stats_ddf_model rm_model(refmodel *m)
{
    stats_ddf_model d;
    memset(&d, 0, sizeof d);
    d.n = m->n;
    d.p = m->p;
    d.x = m->x;
    d.beta = m->beta;
    d.vcov = m->vcov;
    d.reml = m->reml;
    d.sigma2 = m->sigma2;
    d.nvarpar = m->ntheta + 1;
    d.varpar = m->varpar;
    d.devfun_vp = rm_devfun;
    d.vcov_vp = rm_vcovfun;
    d.ctx = m;
    d.nterms = m->nterms;
    d.terms = m->terms;
    return d;
}

/* Relative difference with a floor for values near zero. */
static inline double rm_rel(double a, double b)
{
    double s = fmax(fabs(a), fabs(b));
    return s > 0.0 ? fabs(a - b) / s : 0.0;
}

#endif
