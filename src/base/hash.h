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

#endif
