/* shard.c - deterministic partitions of a cohort by pitcher (shard.h). */
#include "base/shard.h"

#include <stdint.h>
#include <stdlib.h>

int shard_parse(const char *text, shard_spec *out)
{
    if (!text || *text < '1' || *text > '9')
        return -1;
    char *end;
    unsigned long k = strtoul(text, &end, 10);
    if (*end != '/' || end[1] < '1' || end[1] > '9')
        return -1;
    unsigned long n = strtoul(end + 1, &end, 10);
    if (*end || k > n || n > SHARD_MAX)
        return -1;
    out->k = (unsigned)k;
    out->n = (unsigned)n;
    return 0;
}

unsigned shard_of(const char *key, unsigned n)
{
    /* FNV-1a: simple, stable across platforms and releases, which is all a split needs. */
    uint64_t h = 14695981039346656037ull;
    for (const unsigned char *p = (const unsigned char *)key; *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    return (unsigned)(h % n) + 1;
}

int shard_has(const shard_spec *s, const char *key)
{
    return !s || s->n == 0 || shard_of(key, s->n) == s->k;
}
