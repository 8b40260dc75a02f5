/* strpool.h - a pool of distinct strings: each distinct text is stored once and every
 * lookup of equal text returns the same pointer.  The stages that read a view's categorical
 * columns (pitcher codes, pitch types) keep one copy per distinct value instead of one
 * allocation per row, so reading hundreds of thousands of rows costs a hash lookup a cell.
 *
 * Pointers stay valid until strpool_free.  Not thread-safe; distinct pools share nothing. */
#ifndef PITCHLAB_STRPOOL_H
#define PITCHLAB_STRPOOL_H
#include <stddef.h>

typedef struct strpool strpool;

/* A new empty pool, or NULL when out of memory. */
strpool *strpool_alloc(void);
/* Frees the pool and every string in it; accepts NULL. */
void strpool_free(strpool *p);
/* The pooled copy of s (len bytes, need not be NUL-terminated), added when new; NULL when
 * out of memory. */
const char *strpool_intern(strpool *p, const char *s, size_t len);
/* Number of distinct strings held, and string i of them in order of first insertion (NULL
 * for i out of range). */
size_t strpool_count(const strpool *p);
const char *strpool_at(const strpool *p, size_t i);

#endif
