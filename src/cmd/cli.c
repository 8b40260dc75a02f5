/* cli.c - argument helpers and `pitchlab help` (see cli.h). */
#include "cmd/cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const struct cmd_cli_command *cmd_cli_find(const char *name)
{
    for (const struct cmd_cli_command *c = cmd_cli_commands; c->name; c++)
        if (strcmp(c->name, name) == 0)
            return c;
    return NULL;
}

static void remove_args(int *argc, char **argv, int at, int n)
{
    for (int i = at; i + n <= *argc; i++)
        argv[i] = argv[i + n];
    *argc -= n;
}

int cmd_cli_take_value(int *argc, char **argv, const char *name, const char **value, pl_err *err)
{
    size_t len = strlen(name);
    for (int i = 1; i < *argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            return 0;
        if (strncmp(argv[i], name, len) != 0)
            continue;
        if (argv[i][len] == '=') {
            *value = argv[i] + len + 1;
            remove_args(argc, argv, i, 1);
            return 1;
        }
        if (argv[i][len] == '\0') {
            if (i + 1 >= *argc) {
                pl_fail(err, PL_EUSAGE, "%s needs a value (see: pitchlab help %s)", name, argv[0]);
                return -1;
            }
            *value = argv[i + 1];
            remove_args(argc, argv, i, 2);
            return 1;
        }
    }
    return 0;
}

int cmd_cli_put_json(FILE *out, sbuf *b, pl_err *err)
{
    int bad = sbuf_failed(b);
    if (!bad)
        fprintf(out, "%s\n", sbuf_str(b));
    sbuf_free(b);
    return bad ? pl_fail(err, PL_ENOMEM, "out of memory writing JSON") : PL_OK;
}

int cmd_cli_take_flag(int *argc, char **argv, const char *name)
{
    for (int i = 1; i < *argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            return 0;
        if (strcmp(argv[i], name) == 0) {
            remove_args(argc, argv, i, 1);
            return 1;
        }
    }
    return 0;
}

int cmd_cli_no_more_options(int argc, char **argv, const char *cmd, pl_err *err)
{
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0)
            break;
        if (strncmp(argv[i], "--", 2) == 0)
            return pl_fail(err, PL_EUSAGE, "unknown option %s for %s (see: pitchlab help %s)", argv[i], cmd, cmd);
    }
    return PL_OK;
}

void cmd_cli_end_options(int *argc, char **argv)
{
    for (int i = 1; i < *argc; i++)
        if (strcmp(argv[i], "--") == 0) {
            remove_args(argc, argv, i, 1);
            return;
        }
}

int cmd_cli_parse_id(const char *opt, const char *text, long long *id, pl_err *err)
{
    char *end;
    long long v = strtoll(text, &end, 10);
    if (*end || end == text || v < 1)
        return pl_fail(err, PL_EUSAGE, "%s takes a trial id (a positive number), not \"%s\"", opt, text);
    *id = v;
    return PL_OK;
}

int cmd_cli_parse_double(const char *opt, const char *text, double *x, pl_err *err)
{
    char *end;
    double v = strtod(text, &end);
    if (*end || end == text || !isfinite(v))
        return pl_fail(err, PL_EUSAGE, "%s takes a number, not \"%s\"", opt, text);
    *x = v;
    return PL_OK;
}

int cmd_cli_parse_size(const char *opt, const char *text, size_t *x, pl_err *err)
{
    char *end;
    long long v = strtoll(text, &end, 10);
    if (*end || end == text || v < 1)
        return pl_fail(err, PL_EUSAGE, "%s takes a positive whole number, not \"%s\"", opt, text);
    *x = (size_t)v;
    return PL_OK;
}

int cmd_cli_parse_jobs(const char *opt, const char *text, int *jobs, pl_err *err)
{
    char *end;
    long v = strtol(text, &end, 10);
    if (*end || end == text || v < 1 || v > CMD_CLI_MAX_JOBS)
        return pl_fail(err, PL_EUSAGE, "%s takes a number from 1 to %d, not \"%s\"", opt, CMD_CLI_MAX_JOBS, text);
    *jobs = (int)v;
    return PL_OK;
}

int cmd_cli_parse_shard(const char *opt, const char *text, shard_spec *shard, pl_err *err)
{
    if (!text || shard_parse(text, shard) != 0)
        return pl_fail(err, PL_EUSAGE, "%s takes K/N with 1 <= K <= N <= %u (the K-th of N partitions), not \"%s\"",
                       opt, SHARD_MAX, text ? text : "");
    return PL_OK;
}

int cmd_help(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    if (argc > 1) {
        const struct cmd_cli_command *c = cmd_cli_find(argv[1]);
        if (!c)
            return pl_fail(err, PL_EUSAGE, "no command %s (see: pitchlab help)", argv[1]);
        fputs(c->usage, ctx->out);
        return PL_OK;
    }
    fputs("pitchlab - biomechanics of baseball pitching, from C3D files to mixed models\n\n"
          "usage: pitchlab COMMAND [--db PATH] [ARGS...]\n\n"
          "commands:\n", ctx->out);
    for (const struct cmd_cli_command *c = cmd_cli_commands; c->name; c++)
        fprintf(ctx->out, "  %-10s %s\n", c->name, c->summary);
    fputs("\nThe database is --db PATH, else $PITCHLAB_DB, else ./pitchlab.db.\n"
          "pitchlab help COMMAND (or COMMAND alone) prints its usage with an example.\n", ctx->out);
    return PL_OK;
}
