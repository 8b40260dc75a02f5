/* merge.c - combining shard databases into one (merge.h).
 *
 * The shard is ATTACHed to the target's connection as `src`.  Tables are read from the
 * schema itself (columns, row ids, foreign keys, UNIQUE constraints), so a table a later
 * migration adds is merged without code here knowing of it.  Per table with a row id of its
 * own, a map from the shard's ids to the target's is kept; a reference is rewritten through
 * the map of the table it points to, which is merged first (foreign-key order). */
#include "ingest/merge.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/db.h"
#include "base/sbuf.h"

#define INGEST_MERGE_MAX_KEY 16

/* Shard id -> target id.  Shard rows are read in id order, so the shard ids arrive sorted
 * and a binary search finds them. */
typedef struct id_map {
    long long *src, *dst;
    unsigned char *fresh; /* the target row was inserted by this merge */
    size_t n, cap;
} id_map;

typedef struct table_info {
    char *name;
    size_t ncol;
    char **col;
    int idcol;            /* the INTEGER PRIMARY KEY that is a row id of its own, or -1 */
    int *parent;          /* per column: index of the referenced table, or -1 */
    int key[INGEST_MERGE_MAX_KEY];
    int nkey;             /* natural key columns; 0 = all columns */
    int entity_col, entity_id_col; /* extra_value's polymorphic reference, or -1 */
    int skip, state;      /* state: 0 new, 1 being ordered, 2 ordered */
    id_map map;
} table_info;

typedef struct ingest_merge_ctx {
    sqlite3 *db;
    const char *src_path;
    table_info *t;
    size_t nt;
    int *order;
    size_t norder;
    ingest_merge_stats *st;
    pl_err *err;
} ingest_merge_ctx;

/* ---- the id maps -------------------------------------------------------------------- */

static int map_add(id_map *m, long long src, long long dst, int fresh)
{
    if (m->n == m->cap) {
        size_t cap = m->cap ? 2 * m->cap : 256;
        long long *s = realloc(m->src, cap * sizeof *s);
        if (s)
            m->src = s;
        long long *d = s ? realloc(m->dst, cap * sizeof *d) : NULL;
        if (d)
            m->dst = d;
        unsigned char *f = d ? realloc(m->fresh, cap) : NULL;
        if (!f)
            return PL_ENOMEM;
        m->fresh = f;
        m->cap = cap;
    }
    m->src[m->n] = src;
    m->dst[m->n] = dst;
    m->fresh[m->n] = (unsigned char)fresh;
    m->n++;
    return PL_OK;
}

/* The index of src in m, or -1. */
static long map_find(const id_map *m, long long src)
{
    size_t lo = 0, hi = m->n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (m->src[mid] < src)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < m->n && m->src[lo] == src ? (long)lo : -1;
}

static void map_free(id_map *m)
{
    free(m->src);
    free(m->dst);
    free(m->fresh);
}

/* ---- reading the schema ------------------------------------------------------------- */

static int find_table(const ingest_merge_ctx *c, const char *name)
{
    for (size_t i = 0; i < c->nt; i++)
        if (!strcmp(c->t[i].name, name))
            return (int)i;
    return -1;
}

static int find_col(const table_info *t, const char *name)
{
    for (size_t i = 0; i < t->ncol; i++)
        if (!strcmp(t->col[i], name))
            return (int)i;
    return -1;
}

/* Prepares a PRAGMA over one table of the target, e.g. "table_info". */
static int pragma(ingest_merge_ctx *c, const char *what, const char *table, sqlite3_stmt **st)
{
    sbuf q = {0};
    sbuf_addf(&q, "PRAGMA main.%s(", what);
    sbuf_add_quoted(&q, table);
    sbuf_adds(&q, ")");
    int rc = sbuf_failed(&q) ? pl_fail(c->err, PL_ENOMEM, "out of memory") : db_prepare(c->db, sbuf_str(&q), st, c->err);
    sbuf_free(&q);
    return rc;
}

static int load_columns(ingest_merge_ctx *c, table_info *t)
{
    sqlite3_stmt *st;
    int rc = pragma(c, "table_info", t->name, &st);
    int npk = 0, pkcol = -1, pk_is_integer = 0;
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        char **v = realloc(t->col, (t->ncol + 1) * sizeof *v);
        if (!v || !(v[t->ncol] = strdup((const char *)sqlite3_column_text(st, 1)))) {
            if (v)
                t->col = v;
            rc = pl_fail(c->err, PL_ENOMEM, "out of memory");
            break;
        }
        t->col = v;
        int pk = sqlite3_column_int(st, 5);
        if (pk > 0 && pk <= INGEST_MERGE_MAX_KEY) {
            npk++;
            t->key[pk - 1] = (int)t->ncol;
            if (pk == 1) {
                pkcol = (int)t->ncol;
                const char *type = (const char *)sqlite3_column_text(st, 2);
                pk_is_integer = type && !strcasecmp(type, "INTEGER");
            }
        }
        t->ncol++;
    }
    sqlite3_finalize(st);
    if (rc)
        return rc;
    t->parent = malloc((t->ncol ? t->ncol : 1) * sizeof *t->parent);
    if (!t->parent)
        return pl_fail(c->err, PL_ENOMEM, "out of memory");
    for (size_t i = 0; i < t->ncol; i++)
        t->parent[i] = -1;
    /* A lone INTEGER PRIMARY KEY is the row id; it is the table's own id unless it is also
     * a reference (trial_kinematics.trial_id), which the foreign keys handle. */
    t->idcol = npk == 1 && pk_is_integer ? pkcol : -1;
    t->nkey = t->idcol >= 0 ? 0 : npk;
    t->entity_col = find_col(t, "entity");
    t->entity_id_col = find_col(t, "entity_id");
    if (t->entity_col < 0 || t->entity_id_col < 0)
        t->entity_col = t->entity_id_col = -1;
    return PL_OK;
}

static int load_foreign_keys(ingest_merge_ctx *c, table_info *t)
{
    sqlite3_stmt *st;
    int rc = pragma(c, "foreign_key_list", t->name, &st);
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        const char *parent = (const char *)sqlite3_column_text(st, 2);
        int col = find_col(t, (const char *)sqlite3_column_text(st, 3));
        int p = find_table(c, parent);
        if (col < 0 || p < 0 || c->t[p].idcol < 0)
            rc = pl_fail(c->err, PL_EUNSUPPORTED, "merge: %s references %s by something other than its id",
                         t->name, parent);
        else if (col == t->idcol)
            t->idcol = -1, t->parent[col] = p, t->nkey = 1, t->key[0] = col;
        else
            t->parent[col] = p;
    }
    sqlite3_finalize(st);
    return rc;
}

/* A table with a row id of its own is matched by its first UNIQUE constraint. */
static int load_unique_key(ingest_merge_ctx *c, table_info *t)
{
    if (t->idcol < 0)
        return PL_OK;
    sqlite3_stmt *st, *ix;
    int rc = pragma(c, "index_list", t->name, &st);
    while (!rc && t->nkey == 0 && sqlite3_step(st) == SQLITE_ROW) {
        const char *origin = (const char *)sqlite3_column_text(st, 3);
        if (!sqlite3_column_int(st, 2) || !origin || strcmp(origin, "u"))
            continue;
        if ((rc = pragma(c, "index_info", (const char *)sqlite3_column_text(st, 1), &ix)))
            break;
        while (sqlite3_step(ix) == SQLITE_ROW && t->nkey < INGEST_MERGE_MAX_KEY) {
            int col = find_col(t, (const char *)sqlite3_column_text(ix, 2));
            if (col >= 0)
                t->key[t->nkey++] = col;
        }
        sqlite3_finalize(ix);
    }
    sqlite3_finalize(st);
    return rc;
}

/* Tables the shard has and the target lacks (`import table`) are created from the shard's
 * own statement. */
static int create_missing_tables(ingest_merge_ctx *c)
{
    sqlite3_stmt *st;
    int rc = db_prepare(c->db,
                        "SELECT sql FROM src.sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
                        "AND name NOT IN (SELECT name FROM main.sqlite_schema WHERE type = 'table')",
                        &st, c->err);
    while (!rc && sqlite3_step(st) == SQLITE_ROW)
        rc = db_exec(c->db, (const char *)sqlite3_column_text(st, 0), "creating a table of the shard", c->err);
    sqlite3_finalize(st);
    return rc;
}

/* Results of the whole cohort: meta, fit, curve and whatever refers to a skipped table. */
static int skipped(ingest_merge_ctx *c, table_info *t)
{
    if (!strcmp(t->name, "meta") || !strcmp(t->name, "fit") || !strcmp(t->name, "curve"))
        return 1;
    for (size_t i = 0; i < t->ncol; i++)
        if (t->parent[i] >= 0 && skipped(c, &c->t[t->parent[i]]))
            return 1;
    return 0;
}

static void order_table(ingest_merge_ctx *c, int i)
{
    table_info *t = &c->t[i];
    if (t->state)
        return;
    t->state = 1;
    for (size_t k = 0; k < t->ncol; k++)
        if (t->parent[k] >= 0 && t->parent[k] != i)
            order_table(c, t->parent[k]);
    t->state = 2;
    c->order[c->norder++] = i;
}

static int load_tables(ingest_merge_ctx *c)
{
    sqlite3_stmt *st;
    int rc = db_prepare(c->db,
                        "SELECT name FROM main.sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
                        "AND name IN (SELECT name FROM src.sqlite_schema WHERE type = 'table') ORDER BY name",
                        &st, c->err);
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        table_info *v = realloc(c->t, (c->nt + 1) * sizeof *v);
        if (!v)
            rc = pl_fail(c->err, PL_ENOMEM, "out of memory");
        else {
            c->t = v;
            memset(&v[c->nt], 0, sizeof v[c->nt]);
            if (!(v[c->nt].name = strdup((const char *)sqlite3_column_text(st, 0))))
                rc = pl_fail(c->err, PL_ENOMEM, "out of memory");
            c->nt++;
        }
    }
    sqlite3_finalize(st);
    for (size_t i = 0; !rc && i < c->nt; i++)
        rc = load_columns(c, &c->t[i]);
    for (size_t i = 0; !rc && i < c->nt; i++)
        rc = load_foreign_keys(c, &c->t[i]);
    for (size_t i = 0; !rc && i < c->nt; i++)
        rc = load_unique_key(c, &c->t[i]);
    if (rc)
        return rc;
    if (!(c->order = malloc((c->nt ? c->nt : 1) * sizeof *c->order)))
        return pl_fail(c->err, PL_ENOMEM, "out of memory");
    /* Polymorphic references (entity, entity_id) can point at any table: those go last. */
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < c->nt; i++)
            if ((c->t[i].entity_col >= 0) == pass)
                order_table(c, (int)i);
    for (size_t i = 0; i < c->nt; i++)
        c->t[i].skip = skipped(c, &c->t[i]);
    return PL_OK;
}

/* ---- copying one table -------------------------------------------------------------- */

static int values_equal(sqlite3_value *a, sqlite3_value *b)
{
    int ta = sqlite3_value_type(a), tb = sqlite3_value_type(b);
    if (ta != tb)
        return 0;
    switch (ta) {
    case SQLITE_NULL:
        return 1;
    case SQLITE_INTEGER:
        return sqlite3_value_int64(a) == sqlite3_value_int64(b);
    case SQLITE_FLOAT:
        return sqlite3_value_double(a) == sqlite3_value_double(b);
    default: {
        int n = sqlite3_value_bytes(a);
        const void *pa = ta == SQLITE_TEXT ? (const void *)sqlite3_value_text(a) : sqlite3_value_blob(a);
        const void *pb = ta == SQLITE_TEXT ? (const void *)sqlite3_value_text(b) : sqlite3_value_blob(b);
        return n == sqlite3_value_bytes(b) && (n == 0 || memcmp(pa, pb, (size_t)n) == 0);
    }
    }
}

typedef struct table_stmts {
    sqlite3_stmt *read, *find, *insert;
    sqlite3_stmt *find_full; /* by every column, when there is no natural key */
} table_stmts;

static void list_columns(sbuf *b, const table_info *t, int skip_id)
{
    int first = 1;
    for (size_t i = 0; i < t->ncol; i++) {
        if (skip_id && (int)i == t->idcol)
            continue;
        if (!first)
            sbuf_adds(b, ", ");
        sbuf_add_quoted(b, t->col[i]);
        first = 0;
    }
}

/* WHERE c1 IS ?k1 AND ...: the natural key, or every column but the id (parameters are
 * numbered by column, ?1 = the first column). */
static void where_key(sbuf *b, const table_info *t, int full)
{
    sbuf_adds(b, " WHERE ");
    int first = 1;
    for (size_t i = 0; i < (full ? t->ncol : (size_t)t->nkey); i++) {
        int col = full ? (int)i : t->key[i];
        if (col == t->idcol)
            continue;
        if (!first)
            sbuf_adds(b, " AND ");
        sbuf_add_quoted(b, t->col[col]);
        sbuf_addf(b, " IS ?%d", col + 1);
        first = 0;
    }
    if (first)
        sbuf_adds(b, "0");
}

static int prepare_sbuf(ingest_merge_ctx *c, sbuf *q, sqlite3_stmt **st)
{
    int rc = sbuf_failed(q) ? pl_fail(c->err, PL_ENOMEM, "out of memory") : db_prepare(c->db, sbuf_str(q), st, c->err);
    sbuf_free(q);
    return rc;
}

static int prepare_table(ingest_merge_ctx *c, const table_info *t, table_stmts *s)
{
    sbuf q = {0};
    sbuf_adds(&q, "SELECT ");
    list_columns(&q, t, 0);
    sbuf_adds(&q, " FROM src.");
    sbuf_add_quoted(&q, t->name);
    sbuf_adds(&q, t->idcol >= 0 ? " ORDER BY " : " ORDER BY rowid");
    if (t->idcol >= 0)
        sbuf_add_quoted(&q, t->col[t->idcol]);
    int rc = prepare_sbuf(c, &q, &s->read);
    for (int full = 0; !rc && full < 2; full++) {
        if (!full && t->nkey == 0)
            continue;
        sbuf_adds(&q, "SELECT ");
        list_columns(&q, t, 0);
        sbuf_adds(&q, " FROM main.");
        sbuf_add_quoted(&q, t->name);
        where_key(&q, t, full);
        sbuf_adds(&q, " LIMIT 1");
        rc = prepare_sbuf(c, &q, full ? &s->find_full : &s->find);
    }
    if (!rc) {
        sbuf_adds(&q, "INSERT INTO main.");
        sbuf_add_quoted(&q, t->name);
        sbuf_adds(&q, "(");
        list_columns(&q, t, 1);
        sbuf_adds(&q, ") VALUES (");
        int first = 1;
        for (size_t i = 0; i < t->ncol; i++) {
            if ((int)i == t->idcol)
                continue;
            sbuf_addf(&q, first ? "?%zu" : ", ?%zu", i + 1);
            first = 0;
        }
        sbuf_adds(&q, ")");
        rc = prepare_sbuf(c, &q, &s->insert);
    }
    return rc;
}

static void finalize_table(table_stmts *s)
{
    sqlite3_finalize(s->read);
    sqlite3_finalize(s->find);
    sqlite3_finalize(s->insert);
    sqlite3_finalize(s->find_full);
}

/* Binds the shard row's values to st, references rewritten to the target's ids.  *fresh
 * says whether a referenced row was inserted by this merge (so this row cannot be in the
 * target yet). */
static int bind_row(ingest_merge_ctx *c, const table_info *t, sqlite3_stmt *row, sqlite3_stmt *st, int *fresh,
                    long long src_id)
{
    for (size_t i = 0; i < t->ncol; i++) {
        int p = t->parent[i];
        if ((int)i == t->entity_id_col && sqlite3_column_type(row, (int)i) == SQLITE_INTEGER) {
            const char *entity = (const char *)sqlite3_column_text(row, t->entity_col);
            p = entity ? find_table(c, entity) : -1;
            if (p < 0 || c->t[p].idcol < 0)
                return pl_fail(c->err, PL_EUNSUPPORTED, "merge: %s row %lld names an unknown entity \"%s\"",
                               t->name, src_id, entity ? entity : "");
        }
        if (p >= 0 && sqlite3_column_type(row, (int)i) != SQLITE_NULL) {
            long long id = sqlite3_column_int64(row, (int)i);
            long k = map_find(&c->t[p].map, id);
            if (k < 0)
                return pl_fail(c->err, PL_EDATA, "%s: %s row %lld refers to %s %lld, which the shard does not hold",
                               c->src_path, t->name, src_id, c->t[p].name, id);
            sqlite3_bind_int64(st, (int)i + 1, c->t[p].map.dst[k]);
            *fresh |= c->t[p].map.fresh[k];
        } else {
            /* A column the statement does not use is an unused (or absent) parameter:
             * binding it is harmless, and SQLITE_RANGE for an absent one is ignored. */
            sqlite3_bind_value(st, (int)i + 1, sqlite3_column_value(row, (int)i));
        }
    }
    return PL_OK;
}

static int ingest_merge_table(ingest_merge_ctx *c, table_info *t)
{
    table_stmts s = {0};
    int rc = prepare_table(c, t, &s);
    /* The rewritten shard row, as values, to compare with a matching target row. */
    sqlite3_stmt *echo = NULL;
    if (!rc) {
        sbuf q = {0};
        sbuf_adds(&q, "SELECT ");
        for (size_t i = 0; i < t->ncol; i++)
            sbuf_addf(&q, i ? ", ?%zu" : "?%zu", i + 1);
        rc = prepare_sbuf(c, &q, &echo);
    }
    while (!rc) {
        int step = sqlite3_step(s.read);
        if (step == SQLITE_DONE)
            break;
        if (step != SQLITE_ROW) {
            rc = db_fail(c->db, "reading the shard", c->err);
            break;
        }
        long long src_id = t->idcol >= 0 ? sqlite3_column_int64(s.read, t->idcol) : 0;
        int fresh = 0;
        sqlite3_stmt *find = t->nkey ? s.find : s.find_full;
        if ((rc = bind_row(c, t, s.read, echo, &fresh, src_id)) ||
            (rc = bind_row(c, t, s.read, s.insert, &fresh, src_id)) ||
            (rc = bind_row(c, t, s.read, find, &fresh, src_id)))
            break;
        long long dst_id = 0;
        int found = 0;
        if (!fresh || t->nkey) {
            if (sqlite3_step(echo) != SQLITE_ROW) {
                rc = db_fail(c->db, "merging", c->err);
                break;
            }
            int fs = sqlite3_step(find);
            if (fs == SQLITE_ROW) {
                found = 1;
                for (size_t i = 0; i < t->ncol; i++) {
                    if ((int)i == t->idcol)
                        continue;
                    if (!values_equal(sqlite3_column_value(find, (int)i), sqlite3_column_value(echo, (int)i))) {
                        sbuf key = {0};
                        for (int k = 0; k < t->nkey; k++)
                            sbuf_addf(&key, "%s%s = %s", k ? ", " : "", t->col[t->key[k]],
                                        sqlite3_column_text(echo, t->key[k]) ? (const char *)sqlite3_column_text(echo, t->key[k]) : "NULL");
                        rc = pl_fail(c->err, PL_EDATA,
                                     "%s: %s (%s) is already in the target with a different %s: "
                                     "the shards overlap and disagree; nothing of this shard was merged",
                                     c->src_path, t->name, sbuf_str(&key), t->col[i]);
                        sbuf_free(&key);
                        break;
                    }
                }
                if (t->idcol >= 0)
                    dst_id = sqlite3_column_int64(find, t->idcol);
            } else if (fs != SQLITE_DONE) {
                rc = db_fail(c->db, "looking a row up in the target", c->err);
            }
            sqlite3_reset(echo);
            sqlite3_reset(find);
        }
        sqlite3_clear_bindings(find);
        if (rc)
            break;
        if (found) {
            c->st->matched++;
        } else {
            if (sqlite3_step(s.insert) != SQLITE_DONE) {
                rc = db_fail(c->db, t->name, c->err);
                break;
            }
            dst_id = sqlite3_last_insert_rowid(c->db);
            c->st->copied++;
        }
        sqlite3_reset(s.insert);
        sqlite3_clear_bindings(s.insert);
        sqlite3_clear_bindings(echo);
        if (t->idcol >= 0 && (rc = map_add(&t->map, src_id, dst_id, !found)))
            rc = pl_fail(c->err, PL_ENOMEM, "out of memory");
    }
    sqlite3_finalize(echo);
    finalize_table(&s);
    return rc;
}

/* ---- the whole merge ---------------------------------------------------------------- */

static int check_shard(ingest_merge_ctx *c)
{
    sqlite3_stmt *st;
    long long app = 0, ver = -1, want = -1;
    int rc = db_prepare(c->db, "PRAGMA src.application_id", &st, c->err);
    if (!rc && sqlite3_step(st) == SQLITE_ROW)
        app = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    if (!rc && !(rc = db_prepare(c->db, "PRAGMA src.user_version", &st, c->err))) {
        if (sqlite3_step(st) == SQLITE_ROW)
            ver = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    if (!rc && !(rc = db_prepare(c->db, "PRAGMA main.user_version", &st, c->err))) {
        if (sqlite3_step(st) == SQLITE_ROW)
            want = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    if (rc)
        return rc;
    if (app != DB_APPLICATION_ID)
        return pl_fail(c->err, PL_ENOTDB, "%s: not a pitchlab database", c->src_path);
    if (ver != want)
        return pl_fail(c->err, PL_ENOTDB,
                       "%s: schema version %lld, the target's is %lld (run `pitchlab check --db %s` with this "
                       "pitchlab to bring it up to date)",
                       c->src_path, ver, want, c->src_path);
    return PL_OK;
}

int ingest_merge_database(sqlite3 *into, const char *src_path, ingest_merge_stats *st, pl_err *err)
{
    memset(st, 0, sizeof *st);
    struct stat sb;
    if (stat(src_path, &sb) != 0 || !S_ISREG(sb.st_mode))
        return pl_fail(err, PL_EIO, "%s: no such database file", src_path);
    ingest_merge_ctx c = {.db = into, .src_path = src_path, .st = st, .err = err};
    sqlite3_stmt *at;
    int rc = db_prepare(into, "ATTACH DATABASE ?1 AS src", &at, err);
    if (rc)
        return rc;
    sqlite3_bind_text(at, 1, src_path, -1, SQLITE_STATIC);
    int arc = sqlite3_step(at);
    sqlite3_finalize(at);
    if (arc != SQLITE_DONE)
        return db_fail(into, src_path, err);
    rc = check_shard(&c);
    if (!rc)
        rc = db_begin(into, err);
    if (!rc) {
        rc = create_missing_tables(&c);
        if (!rc)
            rc = load_tables(&c);
        for (size_t i = 0; !rc && i < c.norder; i++) {
            table_info *t = &c.t[c.order[i]];
            if (t->skip)
                continue;
            rc = ingest_merge_table(&c, t);
            st->tables++;
        }
        if (rc)
            db_rollback(into);
        else
            rc = db_commit(into, err);
    }
    for (size_t i = 0; i < c.nt; i++) {
        for (size_t k = 0; k < c.t[i].ncol; k++)
            free(c.t[i].col[k]);
        free(c.t[i].col);
        free(c.t[i].parent);
        free(c.t[i].name);
        map_free(&c.t[i].map);
    }
    free(c.t);
    free(c.order);
    pl_err derr;
    if (db_exec(into, "DETACH DATABASE src", "detaching the shard", &derr) && !rc)
        rc = pl_fail(err, derr.code, "%s", derr.msg);
    return rc;
}
