/* hash.h - a fast 128-bit content hash for change detection of imported files.
 *
 * Not cryptographic: it answers "is this the same file I imported before", at memory speed,
 * so that re-importing an unchanged archive costs little more than reading it.  Two
 * independent 64-bit lanes of multiply-rotate mixing over 8-byte little-endian words. */
#ifndef PITCHLAB_HASH_H
#define PITCHLAB_HASH_H
#include <stddef.h>
#include <stdint.h>

/* Hash of len bytes at p, as 32 lowercase hex digits plus NUL into hex[33]. */
void hash128_hex(const void *p, size_t len, char hex[33]);

/* The two 64-bit lanes of the same hash. */
void hash128(const void *p, size_t len, uint64_t out[2]);

/* The same hash over bytes given in pieces (a file read block by block): begin with the
 * total length, add the bytes in order in pieces of any size, end.  The result equals
 * hash128 / hash128_hex over the whole; adding more or fewer than len bytes is the
 * caller's error (hash128_end then hashes what was added as if it were len bytes long). */
typedef struct hash128_state {
    uint64_t h1, h2;
    size_t len;             /* total length given to hash128_begin */
    unsigned char part[16]; /* bytes of an incomplete 16-byte word */
    size_t npart;
} hash128_state;
void hash128_begin(hash128_state *s, size_t len);
void hash128_add(hash128_state *s, const void *p, size_t n);
void hash128_end(hash128_state *s, uint64_t out[2]);
void hash128_end_hex(hash128_state *s, char hex[33]);

#endif
