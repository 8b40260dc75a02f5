/* jsonnum.c - JSON number lists in text columns (jsonnum.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/jsonnum.h"

void jsonnum_write(sbuf *b, const double *v, size_t n)
{
    sbuf_add(b, "[", 1);
    for (size_t i = 0; i < n; i++) {
        if (i)
            sbuf_add(b, ",", 1);
        sbuf_add_json_number(b, v[i]);
    }
    sbuf_add(b, "]", 1);
}

size_t jsonnum_read(const char *t, double *out, size_t cap)
{
    size_t n = 0;
    while (t && *t && n < cap) {
        if (!strncmp(t, "null", 4)) {
            out[n++] = NAN;
            t += 4;
        } else if ((*t >= '0' && *t <= '9') || *t == '-' || *t == '+' || *t == '.') {
            char *end;
            double v = strtod(t, &end);
            if (end == t) {
                t++;
                continue;
            }
            out[n++] = v;
            t = end;
        } else {
            t++;
        }
    }
    return n;
}
