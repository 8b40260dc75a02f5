/* cli.h - the command table and the small argument helpers the command handlers share.
 *
 * main() looks the command up in cli_commands, strips the global --db option, and calls the
 * handler with the remaining arguments (argv[0] = the command name).  A handler parses its
 * own options with cli_take_*, calls a stage, prints, and returns a pl_code; it never exits.
 * Errors go into *err as one line; main prints "pitchlab: <line>". */
#ifndef PITCHLAB_CLI_H
#define PITCHLAB_CLI_H
#include <stdio.h>

#include "base/err.h"
#include "base/shard.h"

typedef struct cli_ctx {
    const char *db_path;  /* --db, $PITCHLAB_DB or "pitchlab.db" */
    FILE *out;            /* results */
    FILE *msg;            /* progress and warnings (stderr) */
} cli_ctx;

typedef int (*cli_handler)(cli_ctx *ctx, int argc, char **argv, pl_err *err);

struct cli_command {
    const char *name;
    cli_handler handler;
    const char *summary;  /* one line for `pitchlab help` */
    const char *usage;    /* the whole usage text with an example, for `pitchlab help NAME` */
    int min_args;         /* arity (Redis-style): arguments after the name it needs; given
                           * fewer, `pitchlab NAME` prints the usage (0: runs bare) */
};

extern const struct cli_command cli_commands[];

/* The command named name, or NULL. */
const struct cli_command *cli_find(const char *name);

/* Removes "--name VALUE" or "--name=VALUE" from argv (updating *argc) and stores VALUE in
 * *value; returns 1 when found, 0 when absent, -1 when the value is missing (err filled). */
int cli_take_value(int *argc, char **argv, const char *name, const char **value, pl_err *err);

/* Removes a flag "--name" from argv; returns 1 when it was present. */
int cli_take_flag(int *argc, char **argv, const char *name);

/* After a handler has taken its options: PL_EUSAGE naming the first argument that still
 * starts with "--", else PL_OK. */
int cli_no_more_options(int argc, char **argv, const char *cmd, pl_err *err);

/* Removes the first "--" after argv[0] (updating *argc): it ends the options, so that what
 * follows it is an argument even when it starts with "-" (`import c3d -- -x.c3d`).  The
 * cli_take_* helpers and cli_no_more_options stop at it; a handler calls this after them. */
void cli_end_options(int *argc, char **argv);

/* Option values.  Each converts text (the value of option `opt`) or fails with PL_EUSAGE and
 * a message naming the option and the text:
 *   cli_parse_id      a positive integer id (--trial 12)
 *   cli_parse_double  a finite number (--gain 35)
 *   cli_parse_size    a positive whole number (--window 30)
 *   cli_parse_jobs    a thread count from 1 to CLI_MAX_JOBS (--jobs 2) */
#define CLI_MAX_JOBS 64
int cli_parse_id(const char *opt, const char *text, long long *id, pl_err *err) __attribute__((warn_unused_result));
int cli_parse_double(const char *opt, const char *text, double *x, pl_err *err) __attribute__((warn_unused_result));
int cli_parse_size(const char *opt, const char *text, size_t *x, pl_err *err) __attribute__((warn_unused_result));
int cli_parse_jobs(const char *opt, const char *text, int *jobs, pl_err *err) __attribute__((warn_unused_result));
/* cli_parse_shard: the K-th of N partitions (--shard 2/4; shard.h). */
int cli_parse_shard(const char *opt, const char *text, shard_spec *shard, pl_err *err) __attribute__((warn_unused_result));

/* Command handlers, one per top-level command (src/cmd_*.c). */
int cmd_help(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_init(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_param(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_sql(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_import(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_c3d(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_demo(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_synth(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_fit(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_fit_plan(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_compare(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_curve(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_report(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_compute(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_export(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_simulate(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_calibrate(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_emg(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_whatif(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_check(cli_ctx *ctx, int argc, char **argv, pl_err *err);
int cmd_merge(cli_ctx *ctx, int argc, char **argv, pl_err *err);

#endif
