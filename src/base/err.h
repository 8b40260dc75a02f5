/* err.h - the application's error codes and the error record the stages return.
 *
 * Leaf modules (importers/, src/kin, src/dyn, src/stats) have status enums of their own;
 * stage modules translate them into a pl_err that says where the problem is (file, byte
 * offset or CSV line, field) so that main() can print one line and choose the exit status.
 * Nothing here prints. */
#ifndef PITCHLAB_ERR_H
#define PITCHLAB_ERR_H
#include <stddef.h>

typedef enum {
    PL_OK = 0,
    PL_EUSAGE,        /* bad command line */
    PL_EIO,           /* a file could not be read or written */
    PL_ETRUNCATED,    /* input ends before its own counts say it should */
    PL_EMALFORMED,    /* input contradicts its format */
    PL_EUNSUPPORTED,  /* valid input that pitchlab does not handle */
    PL_ENOMEM,        /* allocation failed or a size cap was exceeded */
    PL_EDB,           /* SQLite reported an error */
    PL_ENOTDB,        /* the file is not a pitchlab database */
    PL_ECSV,          /* a CSV file is malformed or has a bad value */
    PL_ENOTFOUND,     /* a named thing (table, view, column, trial, parameter) does not exist */
    PL_EDATA,         /* the data cannot support the request (empty view, constant outcome...) */
    PL_EPARTIAL,      /* a batch finished, but some items failed (each was reported) */
    PL_ECOUNT         /* number of codes; not an error */
} pl_code;

typedef struct pl_err {
    int code;         /* a pl_code */
    char msg[1024];   /* one line, without a trailing newline */
} pl_err;

/* Message for a code; never NULL (unknown codes get a generic text). */
const char *pl_strerror(int code);

/* Records code and a printf-style message in *e (when e is not NULL) and returns code, so
 * that "return pl_fail(e, PL_EIO, "%s: %s", path, strerror(errno));" reads naturally. */
int pl_fail(pl_err *e, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Resets *e to PL_OK with an empty message. */
void pl_clear(pl_err *e);

/* Exit status for a code: 0 success, 2 usage, 1 everything else. */
int pl_exit_status(int code);

#endif
