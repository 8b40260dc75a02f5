/* fit_plan.c - see fit_plan.h.  Parsing of the plan header, the TEMP rewriting of a plan's
 * views, and the run of its steps through fit.h. */
#include "fit/fit_plan.h"

#include <ctype.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "base/db.h"
#include "base/embedded_sql.h"
#include "fit/fit.h"
#include "base/sbuf.h"

static void trim(char *s)
{
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    size_t a = 0;
    while (s[a] == ' ' || s[a] == '\t')
        a++;
    memmove(s, s + a, n - a + 1);
}

/* Splits "a | b | c" into at most n trimmed fields, the last taking the rest of the line
 * (a formula's own bars stay in it); returns how many. */
static size_t split_bar(char *s, char **fields, size_t n)
{
    size_t k = 0;
    char *p = s;
    while (k < n) {
        fields[k++] = p;
        char *bar = k < n ? strchr(p, '|') : NULL;
        if (!bar)
            break;
        *bar = '\0';
        p = bar + 1;
    }
    for (size_t i = 0; i < k; i++)
        trim(fields[i]);
    return k;
}

int fit_plan_parse(const char *text, const char *source, fit_plan_step *steps, size_t cap, size_t *n, pl_err *err)
{
    const char *line = text;
    size_t lineno = 0;
    while (*line) {
        lineno++;
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        char buf[1024];
        snprintf(buf, sizeof buf, "%.*s", (int)(len < sizeof buf ? len : sizeof buf - 1), line);
        int cmp = !strncmp(buf, "-- compare:", 11);
        if (cmp || !strncmp(buf, "-- fit:", 7)) {
            if (*n == cap)
                return pl_fail(err, PL_EMALFORMED, "%s:%zu: more than %zu plan steps", source, lineno, cap);
            fit_plan_step *s = &steps[*n];
            memset(s, 0, sizeof *s);
            char *fields[5];
            size_t k = split_bar(buf + (cmp ? 11 : 7), fields, cmp ? 5 : 3);
            if ((!cmp && k != 3) || (cmp && k != 5))
                return pl_fail(err, PL_EMALFORMED, "%s:%zu: `-- %s` takes %s", source, lineno, cmp ? "compare:" : "fit:",
                               cmp ? "LABEL | VIEW | OUTCOME | BY | GROUP" : "LABEL | VIEW | FORMULA");
            for (size_t i = 0; i < k; i++)
                if (!fields[i][0])
                    return pl_fail(err, PL_EMALFORMED, "%s:%zu: field %zu of the plan step is empty", source, lineno, i + 1);
            s->compare = cmp;
            snprintf(s->label, sizeof s->label, "%.63s", fields[0]);
            snprintf(s->view, sizeof s->view, "%.63s", fields[1]);
            if (cmp) {
                snprintf(s->outcome, sizeof s->outcome, "%.63s", fields[2]);
                snprintf(s->by, sizeof s->by, "%.63s", fields[3]);
                snprintf(s->group, sizeof s->group, "%.63s", fields[4]);
            } else {
                snprintf(s->formula, sizeof s->formula, "%.511s", fields[2]);
            }
            snprintf(s->source, sizeof s->source, "%.127s", source);
            (*n)++;
        }
        line = end ? end + 1 : line + len;
    }
    return PL_OK;
}

int fit_plan_builtin(fit_plan_step *steps, size_t cap, size_t *n, pl_err *err)
{
    *n = 0;
    for (size_t i = 0; i < embedded_sql_count; i++) {
        const struct embedded_sql *f = &embedded_sql_files[i];
        if (strncmp(f->name, "reports/", 8) != 0)
            continue;
        int rc = fit_plan_parse(f->text, f->name, steps, cap, n, err);
        if (rc)
            return rc;
    }
    return PL_OK;
}

/* ---- views on this connection only ------------------------------------------------------ */

/* Does s start with the words of `words` (single spaces in words match any white space),
 * case-insensitively?  Returns the length matched, or 0. */
static size_t starts_words(const char *s, const char *words)
{
    const char *p = s;
    for (const char *w = words; *w; w++) {
        if (*w == ' ') {
            if (!isspace((unsigned char)*p))
                return 0;
            while (isspace((unsigned char)*p))
                p++;
        } else if (tolower((unsigned char)*p) != tolower((unsigned char)*w)) {
            return 0;
        } else {
            p++;
        }
    }
    return (size_t)(p - s);
}

/* The rewritten text: at the start of each line (after white space), "CREATE VIEW" becomes
 * "CREATE TEMP VIEW" and "DROP VIEW IF EXISTS x" becomes "... temp.x" unless x names its
 * schema.  Statements in these files begin lines, so a word inside a string or an
 * expression is left alone. */
static void rewrite_temp(sbuf *out, const char *sql)
{
    int line_start = 1;
    for (const char *p = sql; *p;) {
        if (line_start) {
            while (*p == ' ' || *p == '\t')
                sbuf_add(out, p++, 1);
            size_t k;
            if ((k = starts_words(p, "CREATE VIEW "))) {
                sbuf_adds(out, "CREATE TEMP VIEW ");
                p += k;
            } else if ((k = starts_words(p, "DROP VIEW IF EXISTS "))) {
                sbuf_adds(out, "DROP VIEW IF EXISTS ");
                p += k;
                size_t id = strcspn(p, " \t\r\n;");
                if (!memchr(p, '.', id))
                    sbuf_adds(out, "temp.");
            }
            line_start = 0;
            continue;
        }
        if (*p == '\n')
            line_start = 1;
        sbuf_add(out, p++, 1);
    }
}

int fit_plan_exec_temp(sqlite3 *db, const char *sql, const char *what, pl_err *err)
{
    sbuf b;
    sbuf_init(&b);
    rewrite_temp(&b, sql);
    int rc = sbuf_failed(&b) ? pl_fail(err, PL_ENOMEM, "%s: out of memory", what) : db_exec(db, sbuf_str(&b), what, err);
    sbuf_free(&b);
    return rc;
}

int fit_plan_relation_exists(sqlite3 *db, const char *name)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db,
                           "SELECT 1 FROM sqlite_master WHERE type IN ('table', 'view') AND name = ?1 "
                           "UNION ALL SELECT 1 FROM sqlite_temp_master WHERE type IN ('table', 'view') AND name = ?1",
                           -1, &st, NULL) != SQLITE_OK)
        return 0;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    int found = sqlite3_step(st) == SQLITE_ROW;
    sqlite3_finalize(st);
    return found;
}

int fit_plan_prepare(sqlite3 *db, const char *file_text, const char *file_name, pl_err *err)
{
    if (file_text)
        return fit_plan_exec_temp(db, file_text, file_name, err);
    for (size_t i = 0; i < embedded_sql_count; i++) {
        const struct embedded_sql *f = &embedded_sql_files[i];
        if (strncmp(f->name, "reports/", 8) != 0)
            continue;
        int rc = fit_plan_exec_temp(db, f->text, f->name, err);
        if (rc)
            return rc;
    }
    return PL_OK;
}

/* ---- running ------------------------------------------------------------------------------ */

static int is_plain_name(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') || *s == '_'))
            return 0;
    return 1;
}

static int in_schema(sqlite3 *db, const char *sql, const char *name)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        return 0;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    int found = sqlite3_step(st) == SQLITE_ROW;
    sqlite3_finalize(st);
    return found;
}

/* Runs fmt with name for each of its %w (at most two). */
static int exec_quiet(sqlite3 *db, const char *fmt, const char *name)
{
    char *sql = sqlite3_mprintf(fmt, name, name);
    int rc = sql ? sqlite3_exec(db, sql, NULL, NULL, NULL) : SQLITE_NOMEM;
    sqlite3_free(sql);
    return rc;
}

/* A view evaluated into a table of the same name in the temp schema, which comes first in
 * name resolution: a main view is shadowed by it, a temp view (a plan's or a report's) is
 * replaced (its text kept to re-create it).  The copy goes through a scratch table because
 * a view and a table of one schema cannot share a name. */
int fit_plan_materialize(sqlite3 *db, const char *name, char **temp_view_sql)
{
    *temp_view_sql = NULL;
    if (!is_plain_name(name) || strlen(name) > 200)
        return 0;
    int in_temp = in_schema(db, "SELECT 1 FROM sqlite_temp_master WHERE type = 'view' AND name = ?1", name);
    if (!in_temp && (!in_schema(db, "SELECT 1 FROM sqlite_master WHERE type = 'view' AND name = ?1", name) ||
                     in_schema(db, "SELECT 1 FROM sqlite_temp_master WHERE name = ?1", name)))
        return 0; /* no view, or a main view already shadowed by a temp relation */
    if (!in_temp)
        return exec_quiet(db, "CREATE TEMP TABLE \"%w\" AS SELECT * FROM main.\"%w\"", name) == SQLITE_OK;
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "SELECT sql FROM sqlite_temp_master WHERE type = 'view' AND name = ?1", -1, &st, NULL) !=
        SQLITE_OK)
        return 0;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    char *text = NULL;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0)) {
        size_t len = (size_t)sqlite3_column_bytes(st, 0);
        if ((text = malloc(len + 1)))
            memcpy(text, sqlite3_column_text(st, 0), len + 1);
    }
    sqlite3_finalize(st);
    if (!text)
        return 0;
    int ok = sqlite3_exec(db, "SAVEPOINT pitchlab_materialize", NULL, NULL, NULL) == SQLITE_OK;
    if (ok) {
        ok = exec_quiet(db, "DROP TABLE IF EXISTS temp.pitchlab_materializing", name) == SQLITE_OK &&
             exec_quiet(db, "CREATE TEMP TABLE pitchlab_materializing AS SELECT * FROM temp.\"%w\"", name) == SQLITE_OK &&
             exec_quiet(db, "DROP VIEW temp.\"%w\"", name) == SQLITE_OK &&
             exec_quiet(db, "CREATE TEMP TABLE \"%w\" AS SELECT * FROM temp.pitchlab_materializing", name) == SQLITE_OK &&
             sqlite3_exec(db, "DROP TABLE temp.pitchlab_materializing", NULL, NULL, NULL) == SQLITE_OK;
        if (!ok)
            sqlite3_exec(db, "ROLLBACK TO pitchlab_materialize", NULL, NULL, NULL);
        sqlite3_exec(db, "RELEASE pitchlab_materialize", NULL, NULL, NULL);
    }
    if (!ok) {
        free(text);
        return 0;
    }
    *temp_view_sql = text;
    return 1;
}

int fit_plan_unmaterialize(sqlite3 *db, const char *name, char *temp_view_sql)
{
    int rc = exec_quiet(db, "DROP TABLE IF EXISTS temp.\"%w\"", name) == SQLITE_OK ? PL_OK : PL_EDB;
    if (temp_view_sql) {
        pl_err e;
        pl_clear(&e);
        if (fit_plan_exec_temp(db, temp_view_sql, name, &e)) /* the same text made the view before */
            rc = PL_EDB;
        free(temp_view_sql);
    }
    return rc;
}

static int forget_older(sqlite3 *db, const char *label, long long keep, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, "DELETE FROM fit WHERE label = ?1 AND id <> ?2", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, label, -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 2, keep);
    rc = db_step_reset(db, st, "replacing the earlier fits of a plan step", err);
    sqlite3_finalize(st);
    return rc;
}

/* What computing one step gave: its result (computed, not yet stored) or why it could not
 * be fitted. */
typedef struct step_out {
    fit_result *r;
    char *why;
} step_out;

/* The views one connection has evaluated into temporary tables of the same name
 * (fit_plan_materialize), so that its fits read that snapshot instead of evaluating the view
 * again (pitch_dataset's moment peaks and the poi dataset are costly).  Nothing is written
 * while the steps are computed, so every snapshot of a view, on either connection, holds the
 * same rows.  seen[i]: the view of step i was looked at; made[i] and view_sql[i] as
 * fit_plan_materialize left them, for the first step naming each view. */
typedef struct snapshots {
    sqlite3 *db;
    const fit_plan_step *steps;
    size_t n;
    unsigned char *seen;
    int *made;
    char **view_sql;
} snapshots;

static int snapshots_init(snapshots *sn, sqlite3 *db, const fit_plan_step *steps, size_t n)
{
    sn->db = db;
    sn->steps = steps;
    sn->n = n;
    sn->seen = calloc(n ? n : 1, 1);
    sn->made = calloc(n ? n : 1, sizeof *sn->made);
    sn->view_sql = calloc(n ? n : 1, sizeof *sn->view_sql);
    return sn->seen && sn->made && sn->view_sql;
}

/* Evaluates step i's view once on this connection, before its first fit there. */
static void snapshots_need(snapshots *sn, size_t i)
{
    const char *v = sn->steps[i].view;
    for (size_t j = 0; j < sn->n; j++)
        if (sn->seen[j] && !strcmp(sn->steps[j].view, v))
            return;
    sn->seen[i] = 1;
    sn->made[i] = fit_plan_materialize(sn->db, v, &sn->view_sql[i]); /* without it the fits read the view */
}

/* Restores the views (a failure shows when the next statement names the view) and frees. */
static void snapshots_free(snapshots *sn)
{
    for (size_t i = 0; sn->made && i < sn->n; i++)
        if (sn->made[i])
            fit_plan_unmaterialize(sn->db, sn->steps[i].view, sn->view_sql[i]);
    free(sn->seen);
    free(sn->made);
    free(sn->view_sql);
}

/* Computes step i on the connection of sn into out[i], storing nothing: fit_plan_run stores
 * the results in the plan's order.  Returns PL_ENOMEM only; a step that cannot be fitted
 * keeps its reason in out[i].why. */
static int compute_step(snapshots *sn, size_t i, step_out *out, pl_err *err)
{
    const fit_plan_step *s = &sn->steps[i];
    snapshots_need(sn, i);
    fit_options fo;
    fit_options_default(&fo);
    fo.label = s->label;
    fo.defer_store = 1;
    fit_result *r = NULL;
    pl_err e;
    pl_clear(&e);
    int frc = s->compare ? fit_compare(sn->db, s->view, s->outcome, s->by, s->group, &fo, &r, &e)
                         : fit_run(sn->db, s->view, s->formula, &fo, &r, &e);
    if (frc == PL_ENOMEM)
        return pl_fail(err, frc, "plan step %s: %s", s->label, e.msg);
    if (frc)
        return (out[i].why = strdup(e.msg)) ? PL_OK : pl_fail(err, PL_ENOMEM, "out of memory");
    out[i].r = r;
    return PL_OK;
}

/* The steps over the plan's own views, in plan order, shared by the two connections: the
 * caller's takes them from the back, the second one from the front once its own steps are
 * done, so both stay busy to the end whichever part costs more. */
typedef struct step_queue {
    pthread_mutex_t lock;
    size_t *idx;
    size_t lo, hi;
    int stop;            /* an error on either side: take no more */
} step_queue;

/* The next step index from the front or the back; 0 when none is left. */
static int queue_take(step_queue *q, int back, size_t *i)
{
    pthread_mutex_lock(&q->lock);
    int got = !q->stop && q->lo < q->hi;
    if (got)
        *i = back ? q->idx[--q->hi] : q->idx[q->lo++];
    pthread_mutex_unlock(&q->lock);
    return got;
}

static void queue_stop(step_queue *q)
{
    pthread_mutex_lock(&q->lock);
    q->stop = 1;
    pthread_mutex_unlock(&q->lock);
}

/* The second connection: it computes the steps over views of the database itself
 * (pitch_dataset: the plan's own views live on the caller's connection only), then, with
 * the plan's views made again on it (their text copied from the caller's connection), takes
 * steps of the shared queue.  Nothing is written there: the caller stores every result
 * afterwards in the plan's order, so the fit ids do not depend on which connection computed
 * what or finished first. */
typedef struct plan_job {
    pthread_t tid;
    char *path;
    char *views_sql;     /* the plan's temp views, or NULL: then it takes no shared steps */
    const fit_plan_step *steps;
    size_t n;
    const unsigned char *run;
    step_queue *q;
    step_out *out;
    pl_err err;
    int rc, opened;
} plan_job;

static void *plan_job_run(void *arg)
{
    plan_job *j = arg;
    sqlite3 *db = NULL;
    j->opened = db_open(j->path, DB_OPEN_READONLY, &db, &j->err) == PL_OK;
    if (!j->opened) {
        pl_clear(&j->err); /* the caller's connection computes these steps instead */
        return NULL;
    }
    snapshots sn;
    if (!snapshots_init(&sn, db, j->steps, j->n))
        j->rc = pl_fail(&j->err, PL_ENOMEM, "out of memory");
    for (size_t i = 0; !j->rc && i < j->n; i++)
        if (j->run[i])
            j->rc = compute_step(&sn, i, j->out, &j->err);
    pl_err e;
    pl_clear(&e);
    int shared = !j->rc && j->views_sql && fit_plan_exec_temp(db, j->views_sql, "the plan's views", &e) == PL_OK;
    size_t i;
    while (shared && !j->rc && queue_take(j->q, 0, &i))
        j->rc = compute_step(&sn, i, j->out, &j->err);
    if (j->rc)
        queue_stop(j->q);
    snapshots_free(&sn);
    db_close(db);
    return NULL;
}

/* The CREATE text of the temp views of db, in the order they were made; NULL when there is
 * none or on any failure (the second connection then takes no shared steps). */
static char *temp_views_sql(sqlite3 *db)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db, "SELECT sql FROM sqlite_temp_master WHERE type = 'view' AND sql IS NOT NULL ORDER BY rowid",
                           -1, &st, NULL) != SQLITE_OK)
        return NULL;
    sbuf b;
    sbuf_init(&b);
    int any = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        sbuf_adds(&b, (const char *)sqlite3_column_text(st, 0));
        sbuf_adds(&b, ";\n");
        any = 1;
    }
    sqlite3_finalize(st);
    char *text = any && !sbuf_failed(&b) ? strdup(sbuf_str(&b)) : NULL;
    sbuf_free(&b);
    return text;
}

/* Stores the computed results in the plan's order, each replacing the earlier fits of its
 * label, and reports the steps that could not be fitted, also in the plan's order. */
static int store_steps(sqlite3 *db, const fit_plan_step *steps, size_t n, step_out *out, FILE *msg,
                       fit_plan_stats *st, pl_err *err)
{
    int rc = PL_OK;
    for (size_t i = 0; !rc && i < n; i++) {
        const fit_plan_step *s = &steps[i];
        pl_err e;
        pl_clear(&e);
        const char *why = out[i].why;
        if (out[i].r) {
            int frc = fit_result_store(db, out[i].r, &e);
            if (frc == PL_ENOMEM)
                rc = pl_fail(err, frc, "plan step %s: %s", s->label, e.msg);
            else if (frc)
                why = e.msg;
            else if (!(rc = forget_older(db, s->label, out[i].r->id, err)))
                st->run++;
        }
        if (!rc && why) {
            st->failed++;
            if (msg)
                fprintf(msg, "pitchlab: plan step %s (%s): not fitted: %s\n", s->label, s->source, why);
        }
    }
    return rc;
}

int fit_plan_run(sqlite3 *db, const fit_plan_step *steps, size_t n, const char *only, FILE *msg,
                 fit_plan_stats *st, pl_err *err)
{
    memset(st, 0, sizeof *st);
    if (only) {
        int found = 0;
        for (size_t i = 0; i < n; i++)
            found |= !strcmp(steps[i].label, only);
        if (!found)
            return pl_fail(err, PL_ENOTFOUND, "the plan has no step %s (see: pitchlab fit --plan --list)", only);
    }
    unsigned char *there = calloc(n ? n : 1, 1);
    step_out *out = calloc(n ? n : 1, sizeof *out);
    step_queue q;
    memset(&q, 0, sizeof q);
    q.idx = calloc(n ? n : 1, sizeof *q.idx);
    if (!there || !out || !q.idx) {
        free(there);
        free(out);
        free(q.idx);
        return pl_fail(err, PL_ENOMEM, "out of memory");
    }
    size_t nthere = 0;
    for (size_t i = 0; i < n; i++) {
        if (only && strcmp(steps[i].label, only) != 0) {
            st->skipped++;
            continue;
        }
        int main_view = is_plain_name(steps[i].view) &&
                        in_schema(db, "SELECT 1 FROM sqlite_master WHERE type = 'view' AND name = ?1", steps[i].view) &&
                        !in_schema(db, "SELECT 1 FROM sqlite_temp_master WHERE name = ?1", steps[i].view);
        if (main_view) {
            there[i] = 1;
            nthere++;
        } else {
            q.idx[q.hi++] = i;
        }
    }
    pthread_mutex_init(&q.lock, NULL);
    const char *path = sqlite3_db_filename(db, "main");
    plan_job job;
    memset(&job, 0, sizeof job);
    int parallel = (nthere || q.hi > 1) && path && *path && sqlite3_get_autocommit(db) && (job.path = strdup(path));
    if (parallel) {
        job.views_sql = temp_views_sql(db);
        job.steps = steps;
        job.n = n;
        job.run = there;
        job.q = &q;
        job.out = out;
        pl_clear(&job.err);
        if (pthread_create(&job.tid, NULL, plan_job_run, &job) != 0) {
            free(job.path);
            free(job.views_sql);
            parallel = 0;
        }
    }
    snapshots sn;
    int rc = snapshots_init(&sn, db, steps, n) ? PL_OK : pl_fail(err, PL_ENOMEM, "out of memory");
    size_t i;
    while (!rc && queue_take(&q, 1, &i))
        rc = compute_step(&sn, i, out, err);
    if (rc)
        queue_stop(&q);
    if (parallel) {
        pthread_join(job.tid, NULL);
        free(job.path);
        free(job.views_sql);
        if (!rc && job.rc)
            rc = pl_fail(err, job.rc, "%s", job.err.msg);
    }
    /* Without the second connection (or when it could not be opened) this one computes its
     * steps, and whatever of the queue is left. */
    for (size_t k = 0; !rc && (!parallel || !job.opened) && k < n; k++)
        if (there[k])
            rc = compute_step(&sn, k, out, err);
    while (!rc && queue_take(&q, 1, &i))
        rc = compute_step(&sn, i, out, err);
    snapshots_free(&sn);
    pthread_mutex_destroy(&q.lock);
    if (!rc)
        rc = store_steps(db, steps, n, out, msg, st, err);
    for (size_t k = 0; k < n; k++) {
        fit_result_free(out[k].r);
        free(out[k].why);
    }
    free(out);
    free(there);
    free(q.idx);
    if (!rc && st->failed)
        rc = PL_EPARTIAL;
    return rc;
}
