/* sbuf.h - a growable byte string, for building JSON and SQL values without fixed buffers.
 *
 * An sbuf owns its memory; sbuf_free releases it.  After an allocation failure the buffer
 * stays valid but marked failed (sbuf_failed), and further appends do nothing, so a caller
 * can append freely and check once at the end. */
#ifndef PITCHLAB_SBUF_H
#define PITCHLAB_SBUF_H
#include <stddef.h>

typedef struct sbuf {
    char *s;      /* NUL-terminated text (NULL until the first append) */
    size_t len;
    size_t cap;
    int failed;
} sbuf;

void sbuf_init(sbuf *b);
void sbuf_free(sbuf *b);
void sbuf_reset(sbuf *b);                       /* empties it, keeping the memory */
void sbuf_add(sbuf *b, const char *s, size_t n);
void sbuf_adds(sbuf *b, const char *s);
void sbuf_addf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Appends s as a JSON string literal (quotes, escapes, control characters as \u00XX). */
void sbuf_add_json_string(sbuf *b, const char *s);
/* Appends a double as JSON: %.17g, or null when it is not finite. */
void sbuf_add_json_number(sbuf *b, double v);
/* s in double quotes, each double quote in it doubled: an SQL identifier, a CSV field. */
void sbuf_add_quoted(sbuf *b, const char *s);
/* The text ("" when empty); valid until the next append or sbuf_free. */
const char *sbuf_str(const sbuf *b);
int sbuf_failed(const sbuf *b);

#endif
