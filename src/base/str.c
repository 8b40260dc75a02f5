/* str.c - string helpers the stages share (str.h). */
#include <stdlib.h>
#include <string.h>

#include "base/str.h"

char *str_dup(const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}
