/* ingest_csv.c - the CSV imports: trials, subjects, marker maps, plain tables (ingest.h).
 *
 * Each file is imported in one transaction: the first bad row stops it with an error naming
 * file, line and column, nothing of that file is kept, and the error is recorded in
 * import_error.  Columns pitchlab does not know are kept in extra_value, never dropped. */
#include <ctype.h>
#include <errno.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "csv_in.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "ingest/ingest_int.h"
#include "names.h"
#include "quantity.h"
#include "base/sbuf.h"
#include "base/stage.h"

/* ---- shared helpers ------------------------------------------------------------------ */

static int csv_fail(csv_in *r, pl_err *err)
{
    const csv_in_error *e = csv_in_last_error(r);
    return pl_fail(err, PL_ECSV, "%s", e->message);
}

/* An error at a cell: "FILE:LINE:COL: what". */
static int cell_fail(csv_in *r, size_t col, pl_err *err, const char *what)
{
    return pl_fail(err, PL_ECSV, "%s:%zu:%zu: %s (column %s)", csv_in_name(r), csv_in_row_line(r), col + 1, what,
                   csv_in_column_name(r, col));
}

static int open_csv(const char *path, csv_in **r, pl_err *err)
{
    csv_in_error e;
    int rc = csv_in_open_path(path, r, &e);
    if (rc != CSV_IN_OK)
        return pl_fail(err, rc == CSV_IN_E_IO ? PL_EIO : rc == CSV_IN_E_NOMEM ? PL_ENOMEM : PL_ECSV, "%s", e.message);
    return PL_OK;
}

/* The import_error category of an error that ended a CSV import: a file that cannot be
 * opened, read or written (the database included) or memory that cannot be had is io, any
 * other is the file's (csv, or metadata for a trials CSV). */
static const char *error_category(const pl_err *err, const char *file_kind)
{
    int c = err->code;
    return c == PL_EIO || c == PL_ENOMEM || c == PL_EDB ? INGEST_ERR_IO : file_kind;
}

/* Column index by any of the names (NULL-terminated), or -1. */
static long find_column(csv_in *r, const char *const *names)
{
    for (; *names; names++)
        for (size_t c = 0; c < csv_in_ncolumns(r); c++)
            if (strcasecmp(csv_in_column_name(r, c), *names) == 0)
                return (long)c;
    return -1;
}

static int get_text(csv_in *r, long col, const char **s, pl_err *err)
{
    *s = NULL;
    size_t len;
    if (col < 0)
        return PL_OK;
    if (csv_in_get_text(r, (size_t)col, s, &len) != CSV_IN_OK)
        return csv_fail(r, err);
    if (*s && strlen(*s) != len)
        return cell_fail(r, (size_t)col, err, "text holds a NUL byte");
    return PL_OK;
}

/* Finishes a CSV import: commit, or roll back and record the error. */
static int finish(sqlite3 *db, const char *path, int rc, pl_err *err)
{
    if (!rc)
        rc = db_commit(db, err);
    if (rc) {
        db_rollback(db);
        ingest_record_error(db, path, error_category(err, INGEST_ERR_CSV), -1, 0, 0, err->msg);
    }
    return rc;
}

/* Stores unknown columns of the current row as extra_value rows of (entity, id). */
static int store_extras(sqlite3 *db, csv_in *r, const char *entity, long long id, const unsigned char *known,
                        pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, "INSERT OR REPLACE INTO extra_value(entity, entity_id, name, value) VALUES (?1, ?2, ?3, ?4)",
                        &st, err);
    for (size_t c = 0; !rc && c < csv_in_ncolumns(r); c++) {
        if (known[c])
            continue;
        const char *v;
        rc = get_text(r, (long)c, &v, err);
        if (rc)
            break;
        sqlite3_bind_text(st, 1, entity, -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 2, id);
        sqlite3_bind_text(st, 3, csv_in_column_name(r, c), -1, SQLITE_TRANSIENT);
        db_bind_text(st, 4, v);
        rc = db_step_reset(db, st, "storing an extra column", err);
    }
    sqlite3_finalize(st);
    return rc;
}

/* ---- the problems of one file ---------------------------------------------------------------- */

/* A CSV file is checked whole: every problem of every row is collected (up to
 * CSV_MAX_PROBLEMS listed, the rest counted), rows are stored only while there is none, and a
 * file with any problem is rolled back, so nothing of it is kept. */
#define CSV_MAX_PROBLEMS 100

typedef struct csv_problem {
    size_t line, col, seq;
    char *text;
    const char *category; /* INGEST_ERR_* */
} csv_problem;

typedef struct problems {
    csv_problem v[CSV_MAX_PROBLEMS];
    size_t n, more;
    const char *kind; /* the category of a refused value: csv, or metadata in a trials CSV */
} problems;

static void problem_add_as(problems *p, const char *category, size_t line, size_t col, const char *text)
{
    if (p->n == CSV_MAX_PROBLEMS || !(p->v[p->n].text = strdup(text))) {
        p->more++;
        return;
    }
    p->v[p->n].line = line;
    p->v[p->n].col = col;
    p->v[p->n].seq = p->n;
    p->v[p->n].category = category;
    p->n++;
}

static void problem_add(problems *p, size_t line, size_t col, const char *text)
{
    problem_add_as(p, p->kind ? p->kind : INGEST_ERR_CSV, line, col, text);
}

__attribute__((format(printf, 5, 6)))
static void problem_at(problems *p, const char *file, size_t line, size_t col, const char *fmt, ...)
{
    char what[768], text[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (line && col)
        snprintf(text, sizeof text, "%s:%zu:%zu: %s", file, line, col, what);
    else if (line)
        snprintf(text, sizeof text, "%s:%zu: %s", file, line, what);
    else
        snprintf(text, sizeof text, "%s: %s", file, what);
    problem_add(p, line, col, text);
}

/* A problem at cell col (0-based) of the current row. */
#define problem_cell(p, r, col, ...) problem_at((p), csv_in_name(r), csv_in_row_line(r), (size_t)(col) + 1, __VA_ARGS__)

/* The reader's last error (a bad number, a ragged row...) as a problem: a csv one, whatever
 * the file. */
static void problem_csv(problems *p, csv_in *r)
{
    const csv_in_error *e = csv_in_last_error(r);
    problem_add_as(p, INGEST_ERR_CSV, e->line, e->column, e->message);
}

static size_t nproblems(const problems *p) { return p->n + p->more; }

static int problem_cmp(const void *a, const void *b)
{
    const csv_problem *x = a, *y = b;
    if (x->line != y->line)
        return x->line < y->line ? -1 : 1;
    if (x->col != y->col)
        return x->col < y->col ? -1 : 1;
    return x->seq < y->seq ? -1 : x->seq > y->seq;
}

/* Ends a checked CSV import: commit when there was neither an error (rc) nor a problem;
 * otherwise roll back and record every problem in import_error, list them on msg (when
 * there are several and msg is not NULL) and sum them up in err. */
static int finish_checked(sqlite3 *db, const char *path, FILE *msg, problems *p, int rc, pl_err *err)
{
    if (!rc && !nproblems(p))
        rc = db_commit(db, err);
    if (rc) {
        db_rollback(db);
        ingest_record_error(db, path, error_category(err, p && p->kind ? p->kind : INGEST_ERR_CSV), -1, 0, 0, err->msg);
    } else if (nproblems(p)) {
        db_rollback(db);
        qsort(p->v, p->n, sizeof p->v[0], problem_cmp);
        int tx = sqlite3_exec(db, "BEGIN", NULL, NULL, NULL) == SQLITE_OK;
        for (size_t i = 0; i < p->n; i++)
            ingest_record_error(db, path, p->v[i].category, -1, (long)p->v[i].line, (long)p->v[i].col, p->v[i].text);
        if (p->more) {
            char more[128];
            snprintf(more, sizeof more, "%zu more problems not listed", p->more);
            ingest_record_error(db, path, p->kind ? p->kind : INGEST_ERR_CSV, -1, 0, 0, more);
        }
        if (tx)
            sqlite3_exec(db, "COMMIT", NULL, NULL, NULL);
        if (msg && nproblems(p) > 1) {
            for (size_t i = 0; i < p->n; i++)
                fprintf(msg, "%s\n", p->v[i].text);
            if (p->more)
                fprintf(msg, "%s: %zu more problems not listed\n", path, p->more);
            rc = pl_fail(err, PL_ECSV, "%s: %zu problems; nothing of the file was imported (listed above and in "
                         "table import_error)", path, nproblems(p));
        } else {
            sbuf b;
            sbuf_init(&b);
            for (size_t i = 0; i < p->n; i++)
                sbuf_addf(&b, "%s%s", i ? "; " : "", p->v[i].text);
            if (p->more)
                sbuf_addf(&b, "; %zu more", p->more);
            rc = pl_fail(err, PL_ECSV, "%s", sbuf_failed(&b) ? p->v[0].text : sbuf_str(&b));
            sbuf_free(&b);
        }
    }
    for (size_t i = 0; i < p->n; i++)
        free(p->v[i].text);
    p->n = p->more = 0;
    return rc;
}

/* ---- checks shared by trials and subjects ----------------------------------------------------- */

static const char *const quantity_examples[] = {
    [NAMES_LENGTH] = "m, cm or in", [NAMES_MASS] = "kg or lb", [NAMES_SPEED] = "mps, mph or kmh",
    [NAMES_TIME] = "s or ms", [NAMES_ANGLE] = "deg or rad"};

/* A measured quantity: columns named BASE_UNIT for each base (aliases: mass and weight). */
typedef struct quantity_spec {
    const char *bases[3]; /* NULL-terminated */
    names_quantity quantity;
    qty_kind kind;
} quantity_spec;

/* Does column `name` belong to `base`: 0 no, 1 the bare base, 2 base_SUFFIX (any suffix
 * with no further '_'). */
static int column_of(const char *name, const char *base)
{
    size_t bl = strlen(base);
    if (strcasecmp(name, base) == 0)
        return 1;
    return strncasecmp(name, base, bl) == 0 && name[bl] == '_' && name[bl + 1] && !strchr(name + bl + 1, '_') ? 2 : 0;
}

/* Header problems of a quantity: a bare name (`height`), an unknown unit (`height_inches`),
 * a unit of another quantity (`height_kg`). */
static void check_quantity_header(csv_in *r, const quantity_spec *q, problems *pb)
{
    for (size_t c = 0; c < csv_in_ncolumns(r); c++) {
        const char *name = csv_in_column_name(r, c);
        for (const char *const *b = q->bases; *b; b++) {
            int k = column_of(name, *b);
            if (k == 1) {
                problem_at(pb, csv_in_name(r), 1, c + 1, "column `%s` names no unit: write %s_UNIT with UNIT %s", name,
                           name, quantity_examples[q->quantity]);
            } else if (k == 2) {
                size_t bl;
                const names_unit *u;
                if (names_unit_split(name, &bl, &u, NULL) != NAMES_OK)
                    problem_at(pb, csv_in_name(r), 1, c + 1, "column `%s`: unknown unit \"%s\" (use %s)", name,
                               name + strlen(*b) + 1, quantity_examples[q->quantity]);
                else if (u->quantity != q->quantity)
                    problem_at(pb, csv_in_name(r), 1, c + 1, "column `%s`: %s is not a unit of this quantity (use %s)",
                               name, u->suffix, quantity_examples[q->quantity]);
            }
        }
    }
}

/* The SI value of quantity q in the current row, from the first non-empty of its unit
 * columns (two that disagree are a problem), range-checked; NaN when none is given.  Marks
 * its columns in known. */
static int measured(csv_in *r, const quantity_spec *q, const qty_ranges *rg, unsigned char *known, double *si,
                    problems *pb)
{
    *si = NAN;
    for (size_t c = 0; c < csv_in_ncolumns(r); c++) {
        const char *name = csv_in_column_name(r, c);
        for (const char *const *b = q->bases; *b; b++) {
            size_t base_len;
            const names_unit *unit;
            if (column_of(name, *b) != 2 || names_unit_split(name, &base_len, &unit, NULL) != NAMES_OK ||
                unit->quantity != q->quantity)
                continue;
            known[c] = 1;
            double v;
            int is_null;
            if (csv_in_get_real(r, c, &v, &is_null) != CSV_IN_OK) {
                problem_csv(pb, r);
                continue;
            }
            if (is_null)
                continue;
            char why[256];
            if (qty_check(rg, q->kind, name, base_len, v, unit, why, sizeof why) != 0) {
                problem_cell(pb, r, c, "%s", why);
                continue;
            }
            double x = v * unit->to_si;
            if (isfinite(*si) && fabs(x - *si) > 1e-6 * fabs(*si))
                problem_cell(pb, r, c, "%s disagrees with another unit column of the same quantity", name);
            else
                *si = x;
        }
    }
    return PL_OK;
}

/* Text of a known column (NULL when empty or absent). */
static const char *text_or_null(csv_in *r, long col, problems *pb)
{
    const char *s = NULL;
    size_t len;
    if (col < 0)
        return NULL;
    if (csv_in_get_text(r, (size_t)col, &s, &len) != CSV_IN_OK) {
        problem_csv(pb, r);
        return NULL;
    }
    if (s && strlen(s) != len) {
        problem_cell(pb, r, col, "column %s: text holds a NUL byte", csv_in_column_name(r, (size_t)col));
        return NULL;
    }
    return s;
}

/* A date column: NULL when empty, else the ISO 8601 extended form in buf (a problem when
 * the cell is not a real ISO 8601 date).  A column named `session` may instead hold a
 * session number, a whole number of other than 8 digits (8 digits are a YYYYMMDD date),
 * as --name-pattern's {session} may. */
static const char *date_or_null(csv_in *r, long col, char buf[11], problems *pb)
{
    const char *s = text_or_null(r, col, pb);
    if (!s)
        return NULL;
    size_t d = strspn(s, "0123456789");
    if (!strcasecmp(csv_in_column_name(r, (size_t)col), "session") && d && !s[d] && d != 8)
        return s;
    if (qty_iso_date(s, strlen(s), buf) != 0) {
        problem_cell(pb, r, col, "%s \"%.40s\" is not a date: write it ISO 8601, YYYY-MM-DD (a day that exists)",
                     csv_in_column_name(r, (size_t)col), s);
        return NULL;
    }
    return buf;
}

/* Keys of rows, to find duplicates once the file is read. */
typedef struct row_key {
    char *key, *label; /* label: how a message names the key */
    size_t line;
} row_key;

typedef struct row_keys {
    row_key *v;
    size_t n, cap;
} row_keys;

static int keys_add(row_keys *k, const char *key, const char *label, size_t line)
{
    if (k->n == k->cap) {
        size_t cap = k->cap ? 2 * k->cap : 256;
        row_key *v = realloc(k->v, cap * sizeof *v);
        if (!v)
            return -1;
        k->v = v;
        k->cap = cap;
    }
    if (!(k->v[k->n].key = strdup(key)))
        return -1;
    if (!(k->v[k->n].label = strdup(label))) {
        free(k->v[k->n].key);
        return -1;
    }
    k->v[k->n++].line = line;
    return 0;
}

static int key_cmp(const void *a, const void *b)
{
    const row_key *x = a, *y = b;
    int c = strcmp(x->key, y->key);
    return c ? c : (x->line < y->line ? -1 : x->line > y->line);
}

/* Reports every row whose key an earlier row already had, then frees the keys. */
static void keys_report(row_keys *k, const char *file, size_t col, problems *pb)
{
    if (k->n > 1)
        qsort(k->v, k->n, sizeof *k->v, key_cmp);
    for (size_t i = 1; i < k->n; i++) {
        size_t first = i - 1;
        while (first > 0 && strcmp(k->v[first - 1].key, k->v[i].key) == 0)
            first--;
        if (strcmp(k->v[first].key, k->v[i].key) == 0) {
            const char *kind = pb->kind;
            pb->kind = INGEST_ERR_DUPLICATE;
            problem_at(pb, file, k->v[i].line, col, "%s is already on line %zu", k->v[i].label, k->v[first].line);
            pb->kind = kind;
        }
    }
    for (size_t i = 0; i < k->n; i++) {
        free(k->v[i].key);
        free(k->v[i].label);
    }
    free(k->v);
    k->v = NULL;
    k->n = k->cap = 0;
}

int ingest_load_ranges(sqlite3 *db, qty_ranges *rg, pl_err *err)
{
    stage_params *pp = NULL;
    int rc = stage_params_open(db, &pp, err);
    for (int k = 0; !rc && k < QTY_COUNT; k++) {
        char name[96];
        for (int m = 0; !rc && m < 2; m++) {
            snprintf(name, sizeof name, "%s_%s", qty_param_stem((qty_kind)k), m ? "max" : "min");
            rc = stage_param(pp, name, &(m ? rg->max : rg->min)[k], err);
        }
    }
    stage_params_close(pp);
    return rc;
}

/* ---- trials.csv ------------------------------------------------------------------------ */

/* The absolute path a trials.csv `file` cell names: relative paths are relative to the CSV's
 * folder; an existing file is resolved like the C3D importer resolves it (realpath).
 * Returns -1 when the path is too long, 1 when no such file exists (out then holds the
 * joined path), 0 otherwise. */
static int resolve_trial_path(const char *csv_dir, const char *file, char out[PATH_MAX])
{
    char joined[PATH_MAX];
    if (file[0] == '/') {
        if (strlen(file) >= sizeof joined)
            return -1;
        snprintf(joined, sizeof joined, "%s", file);
    } else if ((size_t)snprintf(joined, sizeof joined, "%s/%s", csv_dir, file) >= sizeof joined) {
        return -1;
    }
    if (realpath(joined, out))
        return 0;
    snprintf(out, PATH_MAX, "%s", joined);
    return 1;
}

static const quantity_spec q_ball_speed = {{"ball_speed", "speed", NULL}, NAMES_SPEED, QTY_BALL_SPEED};

int ingest_trials_csv(sqlite3 *db, const char *path, size_t *nrows, pl_err *err)
{
    return ingest_trials_csv_to(db, path, NULL, NULL, nrows, err);
}

int ingest_trials_csv_shard(sqlite3 *db, const char *path, const shard_spec *shard, size_t *nrows, pl_err *err)
{
    return ingest_trials_csv_to(db, path, shard, NULL, nrows, err);
}

int ingest_trials_csv_to(sqlite3 *db, const char *path, const shard_spec *shard, FILE *msg, size_t *nrows,
                         pl_err *err)
{
    *nrows = 0;
    csv_in *r;
    int rc = open_csv(path, &r, err);
    if (rc) {
        ingest_record_error(db, path, error_category(err, INGEST_ERR_CSV), -1, 0, 0, err->msg);
        return rc;
    }
    static const char *const c_file[] = {"file", "path", "filename", NULL};
    static const char *const c_pitcher[] = {"pitcher", NULL};
    static const char *const c_date[] = {"session_date", "session", NULL};
    static const char *const c_type[] = {"pitch_type", NULL};
    static const char *const c_num[] = {"pitch_number", NULL};
    static const char *const c_kind[] = {"kind", NULL};
    long cf = find_column(r, c_file), cp = find_column(r, c_pitcher), cd = find_column(r, c_date),
         ct = find_column(r, c_type), cn = find_column(r, c_num), ck = find_column(r, c_kind);
    if (cf < 0) {
        rc = pl_fail(err, PL_ECSV, "%s:1: no `file` column (trials.csv needs file, pitcher, session_date, ...)", path);
        csv_in_close(r);
        ingest_record_error(db, path, INGEST_ERR_METADATA, -1, 1, 0, err->msg);
        return rc;
    }
    problems *pb = calloc(1, sizeof *pb);
    if (pb)
        pb->kind = INGEST_ERR_METADATA; /* what the trials are: file, pitcher, session, pitch */
    size_t ncol = csv_in_ncolumns(r);
    unsigned char *known = calloc(ncol, 1);
    long cols[] = {cf, cp, cd, ct, cn, ck};
    for (size_t i = 0; known && i < sizeof cols / sizeof cols[0]; i++)
        if (cols[i] >= 0)
            known[cols[i]] = 1;

    char csv_real[PATH_MAX], csv_dir[PATH_MAX];
    if (!realpath(path, csv_real))
        snprintf(csv_real, sizeof csv_real, "%s", path);
    snprintf(csv_dir, sizeof csv_dir, "%s", csv_real);
    char *dir = dirname(csv_dir);

    sqlite3_stmt *ins = NULL, *id = NULL;
    qty_ranges rg;
    row_keys keys = {0};
    size_t pitch_rows = 0;
    if (!known || !pb)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc)
        rc = ingest_load_ranges(db, &rg, err);
    if (!rc)
        check_quantity_header(r, &q_ball_speed, pb);
    if (!rc)
        rc = db_begin(db, err);
    if (!rc)
        rc = db_prepare(db,
                        "INSERT INTO trial_manifest(path, pitcher_code, session_date, pitch_type, pitch_number, "
                        "ball_speed_mps, kind, source, line) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9) "
                        "ON CONFLICT(path) DO UPDATE SET pitcher_code = excluded.pitcher_code, "
                        "session_date = excluded.session_date, pitch_type = excluded.pitch_type, "
                        "pitch_number = excluded.pitch_number, ball_speed_mps = excluded.ball_speed_mps, "
                        "kind = excluded.kind, source = excluded.source, line = excluded.line",
                        &ins, err);
    if (!rc)
        rc = db_prepare(db, "SELECT id FROM trial_manifest WHERE path = ?1", &id, err);
    int s = CSV_IN_DONE;
    while (!rc && (s = csv_in_next(r)) == CSV_IN_OK) {
        char datebuf[11];
        const char *file = text_or_null(r, cf, pb), *pitcher = text_or_null(r, cp, pb),
                   *date = date_or_null(r, cd, datebuf, pb), *type = text_or_null(r, ct, pb),
                   *kind = text_or_null(r, ck, pb);
        double speed;
        int64_t num = 0;
        int num_null = 1;
        if (!file)
            problem_cell(pb, r, cf, "empty file name");
        if (cn >= 0 && csv_in_get_int(r, (size_t)cn, &num, &num_null) != CSV_IN_OK)
            problem_csv(pb, r);
        else if (!num_null && num < 1)
            problem_cell(pb, r, cn, "pitch_number must be 1 or more");
        rc = measured(r, &q_ball_speed, &rg, known, &speed, pb);
        if (kind && strcmp(kind, "pitch") && strcmp(kind, "model") && strcmp(kind, "static") && strcmp(kind, "rom")) {
            problem_cell(pb, r, ck, "kind must be pitch, model, static or rom");
            kind = NULL;
        }
        char abs[PATH_MAX];
        int found = file ? resolve_trial_path(dir, file, abs) : -2;
        if (found == -1)
            problem_cell(pb, r, cf, "path too long");
        else if (found == 1)
            problem_cell(pb, r, cf, "no such file: %s (a file is named relative to the CSV's folder)", abs);
        if (found >= 0) {
            char label[PATH_MAX + 16];
            snprintf(label, sizeof label, "file %s", abs);
            if (keys_add(&keys, abs, label, csv_in_row_line(r)))
                rc = pl_fail(err, PL_ENOMEM, "out of memory");
            /* No kind: the file-name rule (x_model.c3d, x_rom.c3d) decides, as on import. */
            const char *row_kind = kind ? kind : names_kind_name(names_trial_kind(abs));
            if (!strcmp(row_kind, "pitch")) {
                pitch_rows++;
                if (ct >= 0 && !type)
                    problem_cell(pb, r, ct, "a pitch needs its pitch_type (or kind model, static or rom)");
            }
        }
        /* Every row is checked, a row of another shard is not stored. */
        if (rc || nproblems(pb) || !shard_has(shard, pitcher ? pitcher : abs))
            continue;
        sqlite3_bind_text(ins, 1, abs, -1, SQLITE_TRANSIENT);
        db_bind_text(ins, 2, pitcher);
        db_bind_text(ins, 3, date);
        db_bind_text(ins, 4, type);
        if (!num_null)
            sqlite3_bind_int64(ins, 5, num);
        db_bind_real(ins, 6, speed);
        /* No kind: NULL, so the file-name rule still decides when the trial arrives. */
        db_bind_text(ins, 7, kind);
        sqlite3_bind_text(ins, 8, csv_real, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(ins, 9, (sqlite3_int64)csv_in_row_line(r));
        rc = db_step_reset(db, ins, "storing a trials.csv row", err);
        if (!rc) {
            sqlite3_bind_text(id, 1, abs, -1, SQLITE_TRANSIENT);
            long long mid = sqlite3_step(id) == SQLITE_ROW ? sqlite3_column_int64(id, 0) : 0;
            sqlite3_reset(id);
            rc = store_extras(db, r, "trial_manifest", mid, known, err);
        }
        if (!rc)
            (*nrows)++;
    }
    if (!rc && s != CSV_IN_DONE)
        problem_csv(pb, r);
    if (pb) {
        keys_report(&keys, path, (size_t)cf + 1, pb);
        if (ct < 0 && pitch_rows)
            problem_at(pb, path, 1, 0, "no pitch_type column, but %zu rows are pitches (give each its pitch_type, "
                       "or a kind of model, static or rom)", pitch_rows);
    }
    sqlite3_finalize(ins);
    sqlite3_finalize(id);
    if (!rc && pb && !nproblems(pb))
        rc = ingest_link_manifest(db, NULL, err);
    free(known);
    csv_in_close(r);
    if (!pb)
        return finish(db, path, rc, err);
    rc = finish_checked(db, path, msg, pb, rc, err);
    free(pb);
    if (rc)
        *nrows = 0;
    return rc;
}

/* ---- subjects.csv ----------------------------------------------------------------------- */

static const quantity_spec q_height = {{"height", NULL, NULL}, NAMES_LENGTH, QTY_HEIGHT};
static const quantity_spec q_mass = {{"mass", "weight", NULL}, NAMES_MASS, QTY_MASS};
static const quantity_spec q_elbow = {{"elbow_width", NULL, NULL}, NAMES_LENGTH, QTY_ELBOW_WIDTH};
static const quantity_spec q_wrist = {{"wrist_width", NULL, NULL}, NAMES_LENGTH, QTY_WRIST_WIDTH};

int ingest_subjects_csv(sqlite3 *db, const char *path, size_t *nrows, pl_err *err)
{
    return ingest_subjects_csv_to(db, path, NULL, NULL, nrows, err);
}

int ingest_subjects_csv_shard(sqlite3 *db, const char *path, const shard_spec *shard, size_t *nrows, pl_err *err)
{
    return ingest_subjects_csv_to(db, path, shard, NULL, nrows, err);
}

int ingest_subjects_csv_to(sqlite3 *db, const char *path, const shard_spec *shard, FILE *msg, size_t *nrows,
                           pl_err *err)
{
    *nrows = 0;
    csv_in *r;
    int rc = open_csv(path, &r, err);
    if (rc) {
        ingest_record_error(db, path, error_category(err, INGEST_ERR_CSV), -1, 0, 0, err->msg);
        return rc;
    }
    static const char *const c_pitcher[] = {"pitcher", NULL};
    static const char *const c_throws[] = {"throws", "hand", NULL};
    static const char *const c_birth[] = {"birth_date", NULL};
    static const char *const c_age[] = {"age", NULL};
    static const char *const c_level[] = {"level", NULL};
    static const char *const c_on[] = {"measured_on", NULL};
    long cp = find_column(r, c_pitcher), ct = find_column(r, c_throws), cb = find_column(r, c_birth),
         ca = find_column(r, c_age), cl = find_column(r, c_level), co = find_column(r, c_on);
    if (cp < 0) {
        rc = pl_fail(err, PL_ECSV, "%s:1: no `pitcher` column (subjects.csv needs pitcher, throws, height, mass)", path);
        csv_in_close(r);
        ingest_record_error(db, path, INGEST_ERR_CSV, -1, 1, 0, err->msg);
        return rc;
    }
    problems *pb = calloc(1, sizeof *pb);
    if (pb)
        pb->kind = INGEST_ERR_CSV;
    size_t ncol = csv_in_ncolumns(r);
    unsigned char *known = calloc(ncol, 1), *row_known = calloc(ncol, 1);
    long cols[] = {cp, ct, cb, ca, cl, co};
    for (size_t i = 0; known && i < sizeof cols / sizeof cols[0]; i++)
        if (cols[i] >= 0)
            known[cols[i]] = 1;
    char csv_real[PATH_MAX];
    if (!realpath(path, csv_real))
        snprintf(csv_real, sizeof csv_real, "%s", path);

    sqlite3_stmt *up = NULL, *del = NULL, *ins = NULL, *len = NULL;
    qty_ranges rg;
    row_keys keys = {0};
    const quantity_spec *specs[] = {&q_height, &q_mass, &q_elbow, &q_wrist};
    if (!known || !row_known || !pb)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc)
        rc = ingest_load_ranges(db, &rg, err);
    for (size_t i = 0; !rc && i < sizeof specs / sizeof specs[0]; i++)
        check_quantity_header(r, specs[i], pb);
    if (!rc)
        rc = db_begin(db, err);
    if (!rc)
        rc = db_prepare(db,
                        "INSERT INTO pitcher(code, throws, birth_date, age, level) VALUES (?1, ?2, ?3, ?4, ?5) "
                        "ON CONFLICT(code) DO UPDATE SET throws = coalesce(excluded.throws, throws), "
                        "birth_date = coalesce(excluded.birth_date, birth_date), age = coalesce(excluded.age, age), "
                        "level = coalesce(excluded.level, level) RETURNING id",
                        &up, err);
    if (!rc)
        rc = db_prepare(db,
                        "DELETE FROM anthropometrics WHERE pitcher_id = ?1 AND source = ?2 AND measured_on IS ?3",
                        &del, err);
    if (!rc)
        rc = db_prepare(db,
                        "INSERT INTO anthropometrics(pitcher_id, measured_on, height_m, mass_kg, elbow_width_m, "
                        "wrist_width_m, source) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) RETURNING id",
                        &ins, err);
    if (!rc)
        rc = db_prepare(db, "INSERT INTO anthropometric_length(anthropometrics_id, name, value_m) VALUES (?1, ?2, ?3)",
                        &len, err);
    int s = CSV_IN_DONE;
    while (!rc && (s = csv_in_next(r)) == CSV_IN_OK) {
        memcpy(row_known, known, ncol);
        char birthbuf[11], onbuf[11];
        const char *code = text_or_null(r, cp, pb), *throws = text_or_null(r, ct, pb),
                   *birth = date_or_null(r, cb, birthbuf, pb), *level = text_or_null(r, cl, pb),
                   *on = date_or_null(r, co, onbuf, pb);
        double age = NAN, q[4];
        if (!code)
            problem_cell(pb, r, cp, "empty pitcher code");
        if (ca >= 0) {
            int is_null;
            char why[256];
            if (csv_in_get_real(r, (size_t)ca, &age, &is_null) != CSV_IN_OK) {
                problem_csv(pb, r);
                age = NAN;
            } else if (is_null) {
                age = NAN;
            } else if (qty_check(&rg, QTY_AGE, csv_in_column_name(r, (size_t)ca), 3, age, NULL, why, sizeof why)) {
                problem_cell(pb, r, ca, "%s years", why);
                age = NAN;
            }
        }
        for (size_t i = 0; i < 4; i++)
            measured(r, specs[i], &rg, row_known, &q[i], pb);
        char hand[2] = {0, 0};
        if (throws) {
            if (!strcasecmp(throws, "R") || !strcasecmp(throws, "right"))
                hand[0] = 'R';
            else if (!strcasecmp(throws, "L") || !strcasecmp(throws, "left"))
                hand[0] = 'L';
            else
                problem_cell(pb, r, ct, "throws must be R or L");
        }
        if (code) {
            /* One row per pitcher and measurement date: a second would silently replace the first. */
            sbuf k, l;
            sbuf_init(&k);
            sbuf_init(&l);
            sbuf_addf(&k, "%s%c%s", code, 0x1f, on ? on : "");
            sbuf_addf(&l, "pitcher \"%.60s\"%s%s", code, on ? " measured on " : "", on ? on : "");
            if (sbuf_failed(&k) || sbuf_failed(&l) || keys_add(&keys, sbuf_str(&k), sbuf_str(&l), csv_in_row_line(r)))
                rc = pl_fail(err, PL_ENOMEM, "out of memory");
            sbuf_free(&k);
            sbuf_free(&l);
        }
        /* Any other column whose name ends in a length unit is a measured length. */
        double lengths[64];
        size_t nlen = 0, lcol[64], lbase[64];
        for (size_t c = 0; c < ncol; c++) {
            size_t base_len;
            const names_unit *unit;
            if (row_known[c] || names_unit_split(csv_in_column_name(r, c), &base_len, &unit, NULL) != NAMES_OK ||
                unit->quantity != NAMES_LENGTH)
                continue;
            row_known[c] = 1;
            double v;
            int is_null;
            char why[256];
            if (csv_in_get_real(r, c, &v, &is_null) != CSV_IN_OK)
                problem_csv(pb, r);
            else if (!is_null && qty_check(&rg, QTY_LENGTH, csv_in_column_name(r, c), base_len, v, unit, why,
                                           sizeof why))
                problem_cell(pb, r, c, "%s", why);
            else if (!is_null && nlen < 64) {
                lengths[nlen] = v * unit->to_si;
                lcol[nlen] = c;
                lbase[nlen++] = base_len;
            } else if (!is_null) {
                problem_cell(pb, r, c, "more than 64 measured lengths in one row");
            }
        }
        /* Every row is checked, a row of another shard is not stored. */
        if (rc || nproblems(pb) || !shard_has(shard, code))
            continue;
        sqlite3_bind_text(up, 1, code, -1, SQLITE_TRANSIENT);
        db_bind_text(up, 2, hand[0] ? hand : NULL);
        db_bind_text(up, 3, birth);
        db_bind_real(up, 4, age);
        db_bind_text(up, 5, level);
        long long pid = sqlite3_step(up) == SQLITE_ROW ? sqlite3_column_int64(up, 0) : 0;
        sqlite3_reset(up);
        sqlite3_clear_bindings(up);
        if (!pid) {
            rc = db_fail(db, "storing a pitcher", err);
            break;
        }
        sqlite3_bind_int64(del, 1, pid);
        sqlite3_bind_text(del, 2, csv_real, -1, SQLITE_TRANSIENT);
        db_bind_text(del, 3, on);
        rc = db_step_reset(db, del, "replacing anthropometrics", err);
        if (rc)
            break;
        sqlite3_bind_int64(ins, 1, pid);
        db_bind_text(ins, 2, on);
        for (int i = 0; i < 4; i++)
            db_bind_real(ins, 3 + i, q[i]);
        sqlite3_bind_text(ins, 7, csv_real, -1, SQLITE_TRANSIENT);
        long long aid = sqlite3_step(ins) == SQLITE_ROW ? sqlite3_column_int64(ins, 0) : 0;
        sqlite3_reset(ins);
        sqlite3_clear_bindings(ins);
        if (!aid) {
            rc = db_fail(db, "storing anthropometrics", err);
            break;
        }
        for (size_t i = 0; !rc && i < nlen; i++) {
            sqlite3_bind_int64(len, 1, aid);
            sqlite3_bind_text(len, 2, csv_in_column_name(r, lcol[i]), (int)lbase[i], SQLITE_TRANSIENT);
            sqlite3_bind_double(len, 3, lengths[i]);
            rc = db_step_reset(db, len, "storing a measured length", err);
        }
        if (!rc)
            rc = store_extras(db, r, "pitcher", pid, row_known, err);
        if (!rc)
            (*nrows)++;
    }
    if (!rc && s != CSV_IN_DONE)
        problem_csv(pb, r);
    if (pb)
        keys_report(&keys, path, (size_t)cp + 1, pb);
    sqlite3_finalize(up);
    sqlite3_finalize(del);
    sqlite3_finalize(ins);
    sqlite3_finalize(len);
    free(known);
    free(row_known);
    csv_in_close(r);
    if (!pb)
        return finish(db, path, rc, err);
    rc = finish_checked(db, path, msg, pb, rc, err);
    free(pb);
    if (rc)
        *nrows = 0;
    return rc;
}
/* ---- plain tables -------------------------------------------------------------------------- */

static int is_identifier(const char *s)
{
    if (!s || !(isalpha((unsigned char)*s) || *s == '_'))
        return 0;
    for (; *s; s++)
        if (!(isalnum((unsigned char)*s) || *s == '_'))
            return 0;
    return 1;
}

int ingest_table_csv(sqlite3 *db, const char *table, const char *path, size_t *nrows, pl_err *err)
{
    *nrows = 0;
    if (!is_identifier(table) || strncasecmp(table, "sqlite_", 7) == 0)
        return pl_fail(err, PL_EUSAGE, "table name \"%s\" must be letters, digits and _ (not starting with a digit or sqlite_)", table);
    if (db_relation_exists(db, table))
        return pl_fail(err, PL_EUSAGE, "a table or view named %s already exists; choose another name", table);
    csv_in *r;
    int rc = open_csv(path, &r, err);
    if (rc) {
        ingest_record_error(db, path, error_category(err, INGEST_ERR_CSV), -1, 0, 0, err->msg);
        return rc;
    }
    size_t ncol = csv_in_ncolumns(r);
    sbuf create, insert;
    sbuf_init(&create);
    sbuf_init(&insert);
    sbuf_adds(&create, "CREATE TABLE ");
    sbuf_add_quoted(&create, table);
    sbuf_adds(&create, " (");
    sbuf_adds(&insert, "INSERT INTO ");
    sbuf_add_quoted(&insert, table);
    sbuf_adds(&insert, " VALUES (");
    for (size_t c = 0; c < ncol; c++) {
        if (c) {
            sbuf_adds(&create, ", ");
            sbuf_adds(&insert, ", ");
        }
        sbuf_add_quoted(&create, csv_in_column_name(r, c));
        sbuf_addf(&insert, "?%zu", c + 1);
    }
    sbuf_adds(&create, ")");
    sbuf_adds(&insert, ")");
    sqlite3_stmt *ins = NULL;
    if (sbuf_failed(&create) || sbuf_failed(&insert))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    if (!rc)
        rc = db_begin(db, err);
    if (!rc)
        rc = db_exec(db, sbuf_str(&create), "creating the table", err);
    if (!rc)
        rc = db_prepare(db, sbuf_str(&insert), &ins, err);
    int s;
    while (!rc && (s = csv_in_next(r)) == CSV_IN_OK) {
        for (size_t c = 0; !rc && c < ncol; c++) {
            csv_in_type t;
            if (csv_in_cell_type(r, c, &t) != CSV_IN_OK) {
                rc = csv_fail(r, err);
                break;
            }
            int is_null;
            if (t == CSV_IN_INTEGER) {
                int64_t v;
                if (csv_in_get_int(r, c, &v, &is_null) != CSV_IN_OK)
                    rc = csv_fail(r, err);
                else
                    sqlite3_bind_int64(ins, (int)c + 1, v);
            } else if (t == CSV_IN_REAL) {
                double v;
                if (csv_in_get_real(r, c, &v, &is_null) != CSV_IN_OK)
                    rc = csv_fail(r, err);
                else
                    sqlite3_bind_double(ins, (int)c + 1, v);
            } else if (t == CSV_IN_TEXT) {
                const char *v;
                size_t len;
                if (csv_in_get_raw(r, c, &v, &len) != CSV_IN_OK)
                    rc = csv_fail(r, err);
                else
                    sqlite3_bind_text(ins, (int)c + 1, v, (int)len, SQLITE_TRANSIENT);
            } else {
                sqlite3_bind_null(ins, (int)c + 1);
            }
        }
        if (!rc)
            rc = db_step_reset(db, ins, "storing a row", err);
        if (!rc)
            (*nrows)++;
    }
    if (!rc && s != CSV_IN_DONE)
        rc = csv_fail(r, err);
    sqlite3_finalize(ins);
    sbuf_free(&create);
    sbuf_free(&insert);
    csv_in_close(r);
    return finish(db, path, rc, err);
}

/* ---- marker maps ---------------------------------------------------------------------------- */

int ingest_markers_csv(sqlite3 *db, const char *path, const char *map_name, size_t *nrows, pl_err *err)
{
    *nrows = 0;
    /* First pass: the names module validates every row (known model names, no duplicate
     * labels) with its own line/column messages. */
    csv_in *r;
    int rc = open_csv(path, &r, err);
    names_map *m = NULL;
    if (!rc && names_map_alloc(&m) != NAMES_OK)
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    names_error ne;
    if (!rc && names_map_read_csv(m, r, &ne) != NAMES_OK)
        rc = pl_fail(err, PL_ECSV, "%s", ne.message);
    names_map_free(m);
    csv_in_close(r);
    if (rc) {
        ingest_record_error(db, path, error_category(err, INGEST_ERR_CSV), -1, 0, 0, err->msg);
        return rc;
    }
    /* Second pass: store the rows (same column names as names_map_read_csv accepts). */
    if ((rc = open_csv(path, &r, err)))
        return rc;
    static const char *const c_label[] = {"label", "lab_label", "c3d_label", "file_label", "marker", "from", NULL};
    static const char *const c_model[] = {"model", "model_name", "model_marker", "to", NULL};
    long cl = find_column(r, c_label), cm = find_column(r, c_model);
    char name[256];
    if (map_name && *map_name) {
        snprintf(name, sizeof name, "%s", map_name);
    } else {
        const char *stem;
        size_t len;
        names_path_stem(path, &stem, &len);
        snprintf(name, sizeof name, "%.*s", (int)(len < 255 ? len : 255), stem);
    }
    char csv_real[PATH_MAX];
    if (!realpath(path, csv_real))
        snprintf(csv_real, sizeof csv_real, "%s", path);
    sqlite3_stmt *st = NULL, *ins = NULL;
    long long map_id = 0;
    rc = db_begin(db, err);
    if (!rc)
        rc = db_prepare(db, "INSERT INTO marker_map(name, source) VALUES (?1, ?2) "
                            "ON CONFLICT(name) DO UPDATE SET source = excluded.source RETURNING id", &st, err);
    if (!rc) {
        sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 2, csv_real, -1, SQLITE_STATIC);
        map_id = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int64(st, 0) : 0;
        if (!map_id)
            rc = db_fail(db, "storing the marker map", err);
    }
    sqlite3_finalize(st);
    if (!rc) {
        char sql[96];
        snprintf(sql, sizeof sql, "DELETE FROM marker_map_entry WHERE marker_map_id = %lld", map_id);
        rc = db_exec(db, sql, "replacing the marker map", err);
    }
    if (!rc)
        rc = db_prepare(db, "INSERT INTO marker_map_entry(marker_map_id, label, model_name) VALUES (?1, ?2, ?3)", &ins,
                        err);
    int s;
    while (!rc && (s = csv_in_next(r)) == CSV_IN_OK) {
        const char *label, *model;
        rc = get_text(r, cl, &label, err);
        if (!rc)
            rc = get_text(r, cm, &model, err);
        if (rc || !label)
            continue;
        const char *canon = model ? names_model_canonical(model) : NULL;
        sqlite3_bind_int64(ins, 1, map_id);
        sqlite3_bind_text(ins, 2, label, -1, SQLITE_TRANSIENT);
        /* An empty model cell marks the label as deliberately unmapped. */
        sqlite3_bind_text(ins, 3, canon ? canon : "", -1, SQLITE_STATIC);
        rc = db_step_reset(db, ins, "storing a marker map entry", err);
        if (!rc)
            (*nrows)++;
    }
    if (!rc && s != CSV_IN_DONE)
        rc = csv_fail(r, err);
    sqlite3_finalize(ins);
    csv_in_close(r);
    return finish(db, path, rc, err);
}
