/* progress.h - a one-line progress bar for long work (imports, compute over a cohort).
 *
 * Drawn on a stream only when that stream is a terminal; on a pipe or file it prints
 * nothing, so logs and tests stay clean.  Redraws at most ten times a second. */
#ifndef PITCHLAB_PROGRESS_H
#define PITCHLAB_PROGRESS_H
#include <stdint.h>
#include <stdio.h>

typedef struct progress {
    FILE *out;          /* NULL when not a terminal: every call is then a no-op */
    const char *what;
    uint64_t total;
    double started, last_draw;
} progress;

/* Starts a bar for `total` units of work on stream (usually stderr). */
void progress_start(progress *p, FILE *stream, const char *what, uint64_t total);

/* Shows that `done` units are finished; `bytes` (0 to omit) adds a MB/s figure. */
void progress_update(progress *p, uint64_t done, uint64_t bytes);

/* Clears the line. */
void progress_end(progress *p);

/* Seconds on a monotonic clock. */
double progress_now(void);

#endif
