/* bigmem.h - allocation of the large per-row arrays of a model (design matrices, level
 * codes, the columns read from a view) in huge pages where the kernel offers them.
 *
 * A fit of 600,000 rows touches about 100 MB of fresh memory once.  In 4 KiB pages that is
 * 25,000 page faults, measured at a fifth of the whole `fit` command's CPU time (and more
 * on a virtual machine, where a fault costs several microseconds); in 2 MiB pages it is 50.
 * Blocks of at least STATS_BIGMEM_MIN_BYTES are therefore aligned to 2 MiB, rounded up to whole
 * 2 MiB pages and advised as transparent huge pages (madvise MADV_HUGEPAGE: honoured when
 * /sys/kernel/mm/transparent_hugepage/enabled is "madvise" or "always").  Where the advice
 * is refused or unknown nothing changes but the speed.  Smaller blocks are plain malloc.
 *
 * Every block is an ordinary malloc block: freed with free, and realloc may be called on
 * it (stats_bigmem_realloc keeps a grown block in huge pages). */
#ifndef PITCHLAB_STATS_BIGMEM_H
#define PITCHLAB_STATS_BIGMEM_H
#include <stddef.h>

#define STATS_BIGMEM_MIN_BYTES ((size_t)1 << 20)

/* malloc(bytes) as above; NULL when out of memory. */
void *stats_bigmem_alloc(size_t bytes);
/* calloc(n, size) likewise (zeroed); NULL when out of memory or n * size overflows. */
void *stats_bigmem_calloc(size_t n, size_t size);
/* realloc(p, bytes) for a block p of old_bytes (bytes >= old_bytes): a block of at least
 * STATS_BIGMEM_MIN_BYTES is a new bigmem block with the old contents, p freed; NULL (p kept) when
 * out of memory. */
void *stats_bigmem_realloc(void *p, size_t old_bytes, size_t bytes);

#endif
