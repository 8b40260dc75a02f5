/* strpool.c - distinct strings by open addressing (strpool.h is the contract). */
#include "base/strpool.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct slot {
    uint64_t hash;
    size_t len;
    size_t item;   /* index into items + 1; 0 = empty */
} slot;

struct strpool {
    size_t cap;    /* slots, a power of two, at least twice count */
    size_t count, items_cap;
    slot *slots;
    char **items;  /* the strings in order of first insertion */
};

/* FNV-1a: short keys, no need for more. */
static uint64_t fnv1a(const char *s, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++)
        h = (h ^ (unsigned char)s[i]) * 1099511628211ull;
    return h;
}

strpool *strpool_alloc(void)
{
    strpool *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->cap = 64;
    if (!(p->slots = calloc(p->cap, sizeof *p->slots))) {
        free(p);
        return NULL;
    }
    return p;
}

void strpool_free(strpool *p)
{
    if (!p)
        return;
    for (size_t i = 0; i < p->count; i++)
        free(p->items[i]);
    free(p->items);
    free(p->slots);
    free(p);
}

size_t strpool_count(const strpool *p) { return p ? p->count : 0; }

const char *strpool_at(const strpool *p, size_t i) { return p && i < p->count ? p->items[i] : NULL; }

static int grow(strpool *p)
{
    size_t cap = 2 * p->cap;
    slot *ns = calloc(cap, sizeof *ns);
    if (!ns)
        return -1;
    for (size_t i = 0; i < p->cap; i++)
        if (p->slots[i].item) {
            size_t j = (size_t)p->slots[i].hash & (cap - 1);
            while (ns[j].item)
                j = (j + 1) & (cap - 1);
            ns[j] = p->slots[i];
        }
    free(p->slots);
    p->slots = ns;
    p->cap = cap;
    return 0;
}

const char *strpool_intern(strpool *p, const char *s, size_t len)
{
    if (!p || (!s && len))
        return NULL;
    /* Keep the table at most half full; a failed growth leaves room until it is full. */
    if ((p->count + 1) * 2 > p->cap && grow(p) && p->count + 1 >= p->cap)
        return NULL;
    uint64_t h = fnv1a(s, len);
    size_t j = (size_t)h & (p->cap - 1);
    while (p->slots[j].item) {
        const slot *e = &p->slots[j];
        const char *t = p->items[e->item - 1];
        if (e->hash == h && e->len == len && memcmp(t, s, len) == 0)
            return t;
        j = (j + 1) & (p->cap - 1);
    }
    if (p->count == p->items_cap) {
        size_t ncap = p->items_cap ? 2 * p->items_cap : 32;
        char **ni = realloc(p->items, ncap * sizeof *ni);
        if (!ni)
            return NULL;
        p->items = ni;
        p->items_cap = ncap;
    }
    char *c = malloc(len + 1);
    if (!c)
        return NULL;
    if (len)
        memcpy(c, s, len);
    c[len] = '\0';
    p->items[p->count++] = c;
    p->slots[j] = (slot){.hash = h, .len = len, .item = p->count};
    return c;
}
