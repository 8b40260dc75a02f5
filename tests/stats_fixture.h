/* stats_fixture.h - reading the lme4 reference fixtures of ../shared/data/stats (a CSV
 * without quoting plus its .ref.json) into a stats_design_frame, for test_lmm.c and
 * test_design.c.  Column types and factor level orders come from the JSON's `columns`.
 * Include after cmocka.h: failures to read a fixture are cmocka assertion failures. */
#ifndef PITCHLAB_STATS_FIXTURE_H
#define PITCHLAB_STATS_FIXTURE_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "stats/design.h"

typedef struct table {
    size_t n, ncol;
    char **names;
    char ***cells;   /* [col][row] */
    double **num;    /* [col][row], NULL for text columns */
    const char ***levels;
    size_t *nlevels;
    stats_design_column *cols;
    char *buf;
} table;

static inline char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    fseek(fp, 0, SEEK_END);
    long sz = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *s = malloc((size_t)sz + 1);
    if (s && fread(s, 1, (size_t)sz, fp) != (size_t)sz) {
        free(s);
        s = NULL;
    }
    fclose(fp);
    if (s) {
        s[sz] = 0;
        if (len) *len = (size_t)sz;
    }
    return s;
}

static inline void table_free(table *t)
{
    for (size_t c = 0; c < t->ncol; c++) {
        free(t->cells[c]);
        free(t->num[c]);
        free(t->levels[c]);
    }
    free(t->names);
    free(t->cells);
    free(t->num);
    free(t->levels);
    free(t->nlevels);
    free(t->cols);
    free(t->buf);
}

/* Reads a fixture CSV (no quoting); column types and level orders from the JSON. */
static inline void table_read(table *t, const char *path, const cJSON *columns)
{
    memset(t, 0, sizeof *t);
    t->buf = slurp(path, NULL);
    assert_non_null(t->buf);
    char *s = t->buf;
    size_t rows = 0;
    for (char *q = s; *q; q++) if (*q == '\n') rows++;
    char *line = strsep(&s, "\n");
    size_t ncol = 1;
    for (char *q = line; *q; q++) if (*q == ',') ncol++;
    t->ncol = ncol;
    t->names = calloc(ncol, sizeof *t->names);
    t->cells = calloc(ncol, sizeof *t->cells);
    t->num = calloc(ncol, sizeof *t->num);
    t->levels = calloc(ncol, sizeof *t->levels);
    t->nlevels = calloc(ncol, sizeof *t->nlevels);
    t->cols = calloc(ncol, sizeof *t->cols);
    for (size_t c = 0; c < ncol; c++) {
        t->names[c] = strsep(&line, ",");
        t->cells[c] = calloc(rows, sizeof **t->cells);
    }
    size_t n = 0;
    char *l;
    while ((l = strsep(&s, "\n")) != NULL) {
        if (!*l) continue;
        for (size_t c = 0; c < ncol; c++) t->cells[c][n] = strsep(&l, ",");
        n++;
    }
    t->n = n;
    for (size_t c = 0; c < ncol; c++) {
        const cJSON *info = cJSON_GetObjectItemCaseSensitive(columns, t->names[c]);
        const char *type = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(info, "type"));
        assert_non_null(type);
        stats_design_column *dc = &t->cols[c];
        dc->name = t->names[c];
        if (strcmp(type, "numeric") == 0 || strcmp(type, "integer") == 0) {
            dc->type = STATS_DESIGN_NUMERIC;
            t->num[c] = malloc(n * sizeof *t->num[c]);
            for (size_t i = 0; i < n; i++) t->num[c][i] = strtod(t->cells[c][i], NULL);
            dc->num = t->num[c];
        } else {
            dc->type = STATS_DESIGN_TEXT;
            dc->text = (const char *const *)t->cells[c];
            const cJSON *lv = cJSON_GetObjectItemCaseSensitive(info, "levels");
            if (cJSON_IsArray(lv)) {
                size_t nl = (size_t)cJSON_GetArraySize(lv);
                t->levels[c] = calloc(nl, sizeof *t->levels[c]);
                for (size_t k = 0; k < nl; k++)
                    t->levels[c][k] = cJSON_GetStringValue(cJSON_GetArrayItem(lv, (int)k));
                t->nlevels[c] = nl;
                dc->levels = t->levels[c];
                dc->nlevels = nl;
            }
        }
    }
}

static inline cJSON *json_read(const char *path)
{
    char *s = slurp(path, NULL);
    assert_non_null(s);
    cJSON *j = cJSON_Parse(s);
    free(s);
    assert_non_null(j);
    return j;
}

static inline double jnum(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static inline const cJSON *jget(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    assert_non_null(v);
    return v;
}

#endif
