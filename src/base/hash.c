/* hash.c - see hash.h.  The mixing constants are odd 64-bit numbers with well-spread bits
 * (from the golden ratio and the MurmurHash3 finaliser); the finaliser avalanches every
 * input bit into every output bit. */
#include "base/hash.h"

#include <stdio.h>
#include <string.h>

static uint64_t rotl64(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

static uint64_t fmix64(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ULL;
    k ^= k >> 33;
    return k;
}

/* A little-endian 64-bit word: memcpy compiles to one load; big-endian hosts swap. */
static uint64_t load_le64(const unsigned char *p)
{
    uint64_t v;
    memcpy(&v, p, sizeof v);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    v = __builtin_bswap64(v);
#endif
    return v;
}

static const uint64_t hash_c1 = 0x87c37b91114253d5ULL, hash_c2 = 0x4cf5ad432745937fULL;

/* One 16-byte word into the two lanes. */
static void hash_word(uint64_t *h1, uint64_t *h2, const unsigned char *p)
{
    uint64_t k1 = load_le64(p), k2 = load_le64(p + 8);
    *h1 ^= rotl64(k1 * hash_c1, 31) * hash_c2;
    *h1 = rotl64(*h1, 27) + *h2;
    *h1 = *h1 * 5 + 0x52dce729;
    *h2 ^= rotl64(k2 * hash_c2, 33) * hash_c1;
    *h2 = rotl64(*h2, 31) + *h1;
    *h2 = *h2 * 5 + 0x38495ab5;
}

void hash128_begin(hash128_state *s, size_t len)
{
    s->h1 = 0x9e3779b97f4a7c15ULL ^ len;
    s->h2 = 0x6a09e667f3bcc909ULL ^ (len * 31);
    s->len = len;
    s->npart = 0;
}

void hash128_add(hash128_state *s, const void *data, size_t n)
{
    const unsigned char *p = data;
    if (s->npart) {
        size_t take = 16 - s->npart < n ? 16 - s->npart : n;
        memcpy(s->part + s->npart, p, take);
        s->npart += take;
        p += take;
        n -= take;
        if (s->npart < 16)
            return;
        hash_word(&s->h1, &s->h2, s->part);
        s->npart = 0;
    }
    for (; n >= 16; p += 16, n -= 16)
        hash_word(&s->h1, &s->h2, p);
    memcpy(s->part, p, n);
    s->npart = n;
}

void hash128_end(hash128_state *s, uint64_t out[2])
{
    unsigned char tail[16] = {0};
    memcpy(tail, s->part, s->npart);
    uint64_t h1 = s->h1, h2 = s->h2;
    h1 ^= rotl64(load_le64(tail) * hash_c1, 31) * hash_c2;
    h2 ^= rotl64(load_le64(tail + 8) * hash_c2, 33) * hash_c1;
    h1 += h2;
    h2 += h1;
    h1 = fmix64(h1);
    h2 = fmix64(h2);
    h1 += h2;
    h2 += h1;
    out[0] = h1;
    out[1] = h2;
}

void hash128_end_hex(hash128_state *s, char hex[33])
{
    uint64_t h[2];
    hash128_end(s, h);
    snprintf(hex, 33, "%016llx%016llx", (unsigned long long)h[0], (unsigned long long)h[1]);
}

void hash128(const void *data, size_t len, uint64_t out[2])
{
    hash128_state s;
    hash128_begin(&s, len);
    hash128_add(&s, data, len);
    hash128_end(&s, out);
}

void hash128_hex(const void *p, size_t len, char hex[33])
{
    uint64_t h[2];
    hash128(p, len, h);
    snprintf(hex, 33, "%016llx%016llx", (unsigned long long)h[0], (unsigned long long)h[1]);
}
