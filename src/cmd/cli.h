/* cli.h - the command table and the small argument helpers the command handlers share.
 *
 * main() looks the command up in cmd_cli_commands, strips the global --db option, and calls the
 * handler with the remaining arguments (argv[0] = the command name).  A handler parses its
 * own options with cli_take_*, calls a stage, prints, and returns a pl_code; it never exits.
 * Errors go into *err as one line; main prints "pitchlab: <line>". */
#ifndef PITCHLAB_CLI_H
#define PITCHLAB_CLI_H
#include <stdio.h>

#include "base/err.h"
#include "base/sbuf.h"
#include "base/shard.h"

typedef struct cmd_cli_ctx {
    const char *db_path;  /* --db, $PITCHLAB_DB or "pitchlab.db" */
    FILE *out;            /* results */
    FILE *msg;            /* progress and warnings (stderr) */
} cmd_cli_ctx;

typedef int (*cmd_cli_handler)(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);

struct cmd_cli_command {
    const char *name;
    cmd_cli_handler handler;
    const char *summary;  /* one line for `pitchlab help` */
    const char *usage;    /* the whole usage text with an example, for `pitchlab help NAME` */
    int min_args;         /* arity (Redis-style): arguments after the name it needs; given
                           * fewer, `pitchlab NAME` prints the usage (0: runs bare) */
};

extern const struct cmd_cli_command cmd_cli_commands[];

/* The command named name, or NULL. */
const struct cmd_cli_command *cmd_cli_find(const char *name);

/* Removes "--name VALUE" or "--name=VALUE" from argv (updating *argc) and stores VALUE in
 * *value; returns 1 when found, 0 when absent, -1 when the value is missing (err filled). */
int cmd_cli_take_value(int *argc, char **argv, const char *name, const char **value, pl_err *err);

/* Prints the JSON text in b and a newline to out, and frees b; PL_ENOMEM (nothing printed)
 * when b ran out of memory while it was written. */
int cmd_cli_put_json(FILE *out, sbuf *b, pl_err *err);

/* Removes a flag "--name" from argv; returns 1 when it was present. */
int cmd_cli_take_flag(int *argc, char **argv, const char *name);

/* After a handler has taken its options: PL_EUSAGE naming the first argument that still
 * starts with "--", else PL_OK. */
int cmd_cli_no_more_options(int argc, char **argv, const char *cmd, pl_err *err);

/* Removes the first "--" after argv[0] (updating *argc): it ends the options, so that what
 * follows it is an argument even when it starts with "-" (`import c3d -- -x.c3d`).  The
 * cli_take_* helpers and cmd_cli_no_more_options stop at it; a handler calls this after them. */
void cmd_cli_end_options(int *argc, char **argv);

/* Option values.  Each converts text (the value of option `opt`) or fails with PL_EUSAGE and
 * a message naming the option and the text:
 *   cmd_cli_parse_id      a positive integer id (--trial 12)
 *   cmd_cli_parse_double  a finite number (--gain 35)
 *   cmd_cli_parse_size    a positive whole number (--window 30)
 *   cmd_cli_parse_jobs    a thread count from 1 to CMD_CLI_MAX_JOBS (--jobs 2) */
#define CMD_CLI_MAX_JOBS 64
int cmd_cli_parse_id(const char *opt, const char *text, long long *id, pl_err *err) __attribute__((warn_unused_result));
int cmd_cli_parse_double(const char *opt, const char *text, double *x, pl_err *err) __attribute__((warn_unused_result));
int cmd_cli_parse_size(const char *opt, const char *text, size_t *x, pl_err *err) __attribute__((warn_unused_result));
int cmd_cli_parse_jobs(const char *opt, const char *text, int *jobs, pl_err *err) __attribute__((warn_unused_result));
/* cmd_cli_parse_shard: the K-th of N partitions (--shard 2/4; shard.h). */
int cmd_cli_parse_shard(const char *opt, const char *text, shard_spec *shard, pl_err *err) __attribute__((warn_unused_result));

/* Command handlers, one per top-level command (src/cmd_*.c). */
int cmd_help(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_init(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_param(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_sql(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_import(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_c3d(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_demo(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_synth(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_fit(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_fit_plan(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_compare(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_curve(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_report(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_compute(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_export(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_simulate(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_calibrate(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_emg(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_whatif(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_check(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_merge(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err);

#endif
