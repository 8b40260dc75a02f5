/* bigmem.c - see bigmem.h. */
#include "stats/bigmem.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#define STATS_BIGMEM_PAGE ((size_t)2 << 20)

void *stats_bigmem_alloc(size_t bytes)
{
    if (bytes < STATS_BIGMEM_MIN_BYTES)
        return malloc(bytes ? bytes : 1);
    if (bytes > SIZE_MAX - STATS_BIGMEM_PAGE)
        return NULL;
    size_t whole = (bytes + STATS_BIGMEM_PAGE - 1) / STATS_BIGMEM_PAGE * STATS_BIGMEM_PAGE;
    void *p = NULL;
    if (posix_memalign(&p, STATS_BIGMEM_PAGE, whole) != 0)
        return NULL;
#ifdef MADV_HUGEPAGE
    (void)madvise(p, whole, MADV_HUGEPAGE); /* advice only: a refusal changes nothing */
#endif
    return p;
}

void *stats_bigmem_calloc(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size)
        return NULL;
    size_t bytes = n * size;
    if (bytes < STATS_BIGMEM_MIN_BYTES)
        return calloc(n ? n : 1, size ? size : 1);
    void *p = stats_bigmem_alloc(bytes);
    if (p)
        memset(p, 0, bytes);
    return p;
}

void *stats_bigmem_realloc(void *p, size_t old_bytes, size_t bytes)
{
    if (bytes < STATS_BIGMEM_MIN_BYTES)
        return realloc(p, bytes ? bytes : 1);
    void *q = stats_bigmem_alloc(bytes);
    if (!q)
        return NULL;
    if (p)
        memcpy(q, p, old_bytes < bytes ? old_bytes : bytes);
    free(p);
    return q;
}
