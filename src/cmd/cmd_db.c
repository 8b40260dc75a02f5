/* cmd_db.c - the commands that act on the database itself: init, param, sql. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cmd/cli.h"
#include "base/db.h"

int cmd_init(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    int rc = cmd_cli_no_more_options(argc, argv, "init", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "init takes no arguments; the path is --db PATH (see: pitchlab help init)");
    const char *path = db_default_path(ctx->db_path);
    sqlite3 *db;
    rc = db_open(path, DB_OPEN_CREATE, &db, err);
    if (rc)
        return rc;
    fprintf(ctx->out, "%s: pitchlab database, schema version %d\n", path, db_schema_version());
    db_close(db);
    return PL_OK;
}

static int param_list(cmd_cli_ctx *ctx, sqlite3 *db, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db,
                        "SELECT name, coalesce(printf('%.10g', value), text_value), unit, source, description "
                        "FROM model_param ORDER BY name",
                        &st, err);
    if (rc)
        return rc;
    fprintf(ctx->out, "%-40s %12s  %-8s %s\n", "name", "value", "unit", "source: description");
    while (sqlite3_step(st) == SQLITE_ROW)
        fprintf(ctx->out, "%-40s %12s  %-8s %s: %s\n", sqlite3_column_text(st, 0), sqlite3_column_text(st, 1),
                sqlite3_column_text(st, 2), sqlite3_column_text(st, 3), sqlite3_column_text(st, 4));
    sqlite3_finalize(st);
    return PL_OK;
}

static int param_set(cmd_cli_ctx *ctx, sqlite3 *db, const char *name, const char *text, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, "SELECT value IS NOT NULL FROM model_param WHERE name = ?1", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    int found = sqlite3_step(st) == SQLITE_ROW;
    int numeric = found && sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    if (!found)
        return pl_fail(err, PL_ENOTFOUND, "no model parameter %s (see: pitchlab param list)", name);

    double v = 0;
    if (numeric) {
        char *end;
        errno = 0;
        v = strtod(text, &end);
        if (end == text || *end || errno || !isfinite(v))
            return pl_fail(err, PL_EUSAGE, "parameter %s is numeric; \"%s\" is not a finite number", name, text);
    }
    char now[32];
    db_now(now, sizeof now);
    rc = db_prepare(db,
                    numeric ? "UPDATE model_param SET value = ?2, changed_at = ?3 WHERE name = ?1"
                            : "UPDATE model_param SET text_value = ?2, changed_at = ?3 WHERE name = ?1",
                    &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
    if (numeric)
        sqlite3_bind_double(st, 2, v);
    else
        sqlite3_bind_text(st, 2, text, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 3, now, -1, SQLITE_STATIC);
    rc = sqlite3_step(st) == SQLITE_DONE ? PL_OK : db_fail(db, "changing the parameter", err);
    sqlite3_finalize(st);
    if (!rc)
        fprintf(ctx->out, "%s = %s\n", name, text);
    return rc;
}

int cmd_param(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const struct cmd_cli_command *self = cmd_cli_find("param");
    if (argc < 2) {
        fputs(self->usage, ctx->out);
        return PL_EUSAGE;
    }
    int rc = cmd_cli_no_more_options(argc, argv, "param", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    int list = strcmp(argv[1], "list") == 0 && argc == 2;
    int set = strcmp(argv[1], "set") == 0 && argc == 4;
    if (!list && !set)
        return pl_fail(err, PL_EUSAGE, "param takes `list` or `set NAME VALUE` (see: pitchlab help param)");
    sqlite3 *db;
    /* list only reads (a read-only database is listed); on a new path it creates the
     * database to list the defaults, as every command does. */
    struct stat sb;
    const char *path = db_default_path(ctx->db_path);
    int exists = !strncmp(path, "file:", 5) || stat(path, &sb) == 0;
    rc = db_open(path, list && exists ? DB_OPEN_READONLY : DB_OPEN_CREATE, &db, err);
    if (rc)
        return rc;
    rc = list ? param_list(ctx, db, err) : param_set(ctx, db, argv[2], argv[3], err);
    db_close(db);
    return rc;
}

/* Prints the rows of a statement as CSV (header line first), quoting fields that need it. */
static void print_csv_field(FILE *out, const char *s)
{
    if (!s)
        return;
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, out);
        return;
    }
    fputc('"', out);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', out);
        fputc(*s, out);
    }
    fputc('"', out);
}

static int run_statements(cmd_cli_ctx *ctx, sqlite3 *db, const char *sql, const char *file, pl_err *err)
{
    const char *tail = sql;
    while (*tail) {
        sqlite3_stmt *st = NULL;
        const char *start = tail;
        while (*start == ' ' || *start == '\t' || *start == '\n' || *start == '\r')
            start++;
        if (sqlite3_prepare_v2(db, tail, -1, &st, &tail) != SQLITE_OK) {
            int line = 1;
            for (const char *p = sql; p < start; p++)
                line += *p == '\n';
            return pl_fail(err, PL_EDB, "%s: statement starting at line %d: %s", file, line, sqlite3_errmsg(db));
        }
        if (!st)
            continue; /* whitespace or a comment */
        int ncol = sqlite3_column_count(st);
        if (ncol > 0) {
            for (int c = 0; c < ncol; c++) {
                if (c)
                    fputc(',', ctx->out);
                print_csv_field(ctx->out, sqlite3_column_name(st, c));
            }
            fputc('\n', ctx->out);
        }
        int s;
        while ((s = sqlite3_step(st)) == SQLITE_ROW) {
            for (int c = 0; c < ncol; c++) {
                if (c)
                    fputc(',', ctx->out);
                print_csv_field(ctx->out, (const char *)sqlite3_column_text(st, c));
            }
            fputc('\n', ctx->out);
        }
        sqlite3_finalize(st);
        if (s != SQLITE_DONE)
            return db_fail(db, file, err);
    }
    return PL_OK;
}

int cmd_sql(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    if (argc < 2) {
        fputs(cmd_cli_find("sql")->usage, ctx->out);
        return PL_EUSAGE;
    }
    int rc = cmd_cli_no_more_options(argc, argv, "sql", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (argc != 2)
        return pl_fail(err, PL_EUSAGE, "sql takes one file (see: pitchlab help sql)");
    FILE *f = fopen(argv[1], "rb");
    if (!f)
        return pl_fail(err, PL_EIO, "%s: %s", argv[1], strerror(errno));
    size_t cap = 1 << 16, len = 0;
    char *sql = malloc(cap);
    size_t got;
    while (sql && (got = fread(sql + len, 1, cap - len - 1, f)) > 0) {
        len += got;
        if (len + 1 == cap) {
            char *bigger = realloc(sql, cap * 2);
            if (!bigger) {
                free(sql);
                sql = NULL;
            }
            sql = bigger;
            cap *= 2;
        }
    }
    int read_err = ferror(f);
    fclose(f);
    if (!sql)
        return pl_fail(err, PL_ENOMEM, "%s: out of memory", argv[1]);
    if (read_err) {
        free(sql);
        return pl_fail(err, PL_EIO, "%s: read error", argv[1]);
    }
    sql[len] = '\0';
    sqlite3 *db;
    rc = db_open(db_default_path(ctx->db_path), DB_OPEN_CREATE, &db, err);
    if (!rc) {
        rc = db_begin(db, err);
        if (!rc)
            rc = run_statements(ctx, db, sql, argv[1], err);
        if (!rc)
            rc = db_commit(db, err);
        if (rc)
            db_rollback(db);
        db_close(db);
    }
    free(sql);
    return rc;
}
