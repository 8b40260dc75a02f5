/* shard.h - deterministic partitions of a cohort, for work spread over many machines.
 *
 * A cohort is split by pitcher, so that a pitcher's session, range-of-motion (GHJC) trial
 * and pitches land in one partition and everything kinematics needs of a trial is in the
 * same shard database.  The partition of a pitcher is a pure function of the pitcher's code
 * and the number of partitions: every machine computes the same split with no coordination,
 * and `pitchlab merge` puts the shards back together.  A trial whose pitcher is unknown
 * (no manifest row, no file-name pattern) is placed by its absolute path instead. */
#ifndef PITCHLAB_SHARD_H
#define PITCHLAB_SHARD_H

/* The K-th of N partitions (1 <= k <= n); n == 0 means "no sharding: everything". */
typedef struct shard_spec {
    unsigned k, n;
} shard_spec;

/* The most partitions a split may have. */
#define SHARD_MAX 65535u

/* Parses "K/N" (decimal, 1 <= K <= N <= SHARD_MAX) into *out.  Returns 0, or -1 when text
 * is not of that form (out untouched). */
int shard_parse(const char *text, shard_spec *out) __attribute__((warn_unused_result));

/* The partition (1..n) of key: FNV-1a (64 bits) of its bytes, modulo n.  n must be > 0. */
unsigned shard_of(const char *key, unsigned n);

/* 1 when key belongs to s (always when s is NULL or s->n == 0), else 0. */
int shard_has(const shard_spec *s, const char *key);

#endif
