/* err.c - the message table of pl_code and the helpers that fill a pl_err. */
#include "base/err.h"

#include <stdarg.h>
#include <stdio.h>

static const char *const pl_messages[PL_ECOUNT] = {
    [PL_OK] = "success",
    [PL_EUSAGE] = "bad command line",
    [PL_EIO] = "input/output error",
    [PL_ETRUNCATED] = "input is truncated",
    [PL_EMALFORMED] = "input is malformed",
    [PL_EUNSUPPORTED] = "input is valid but not supported",
    [PL_ENOMEM] = "out of memory or over a size limit",
    [PL_EDB] = "database error",
    [PL_ENOTDB] = "not a pitchlab database",
    [PL_ECSV] = "bad CSV input",
    [PL_ENOTFOUND] = "not found",
    [PL_EDATA] = "the data cannot support this request",
    [PL_EPARTIAL] = "some items failed",
};

const char *pl_strerror(int code)
{
    if (code < 0 || code >= PL_ECOUNT || !pl_messages[code])
        return "unknown error";
    return pl_messages[code];
}

int pl_fail(pl_err *e, int code, const char *fmt, ...)
{
    if (e) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->msg, sizeof e->msg, fmt, ap);
        va_end(ap);
        e->code = code;
    }
    return code;
}

void pl_clear(pl_err *e)
{
    if (e) {
        e->code = PL_OK;
        e->msg[0] = '\0';
    }
}

int pl_exit_status(int code)
{
    if (code == PL_OK)
        return 0;
    return code == PL_EUSAGE ? 2 : 1;
}
