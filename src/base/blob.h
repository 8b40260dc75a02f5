/* blob.h - the one byte layout of the per-frame series pitchlab stores as BLOBs.
 *
 * Derived series (kinematics, moments, loads) are frames x columns of doubles in memory.
 * Stored, each column is rounded to a grid: a multiple of 2^e, the power of two between
 * 2^-17 and 2^-16 of the column's largest magnitude M (a rounding of at most 7.6e-6 M), far
 * finer than the error of filtered, differentiated motion capture (of the order of 1e-3 of
 * the value or more); the digits below it are that error's noise, which no lossless coder
 * removes.  Checks that need more (the Lagrange/Newton-Euler agreement to 1e-9) are made in
 * memory, before storing.  The grid's integers are predicted per column from the previous
 * frames (the polynomial through the previous 0-3 values, the order whose residuals are
 * shortest), zigzag-coded (small of either sign -> small unsigned), their bytes regrouped by
 * position (all first bytes, then all second bytes, ...) and compressed with zstd.  A series
 * close to another (the Newton-Euler rows beside the Lagrangian ones) can be stored as its
 * integer differences from that reference on the reference's grid (codec 6).
 * Markers, analog channels and segment poses arrive as float32 and are stored bit for bit:
 * the bits mapped to an integer that grows with the value, predicted (order 1 or 2), zigzag,
 * shuffle and zstd.  Byte series (validity masks, camera masks) are zstd alone.  Layout,
 * little-endian:
 *
 *   0  "PLS1"        magic
 *   4  u8 type       1 = float32, 2 = u8, 3 = integers on a per-column grid
 *   5  u8 codec      type 1: 0 = raw float32 values (read, not written); 2 = order-1 and
 *                    3 = order-2 prediction + zigzag + byte shuffle + zstd; type 2: 4 = zstd;
 *                    type 3: 5 = standalone, 6 = differences from a reference
 *   6  u16 columns   the row length
 *   8  u64 count     number of values (frames x columns)
 *   16 payload       type 1, 2: count x 4 bytes raw, or the zstd frame.  Type 3: per column
 *                    an i16 exponent e (value = integer x 2^e) and a u8 prediction order
 *                    (0-3); codec 6 then the u64 FNV-1a hash of the reference BLOB's bytes;
 *                    then the zstd frame of count x 4 bytes: the residuals column by column,
 *                    byte-shuffled.  The integer 0x80000000 is a missing value (NaN).
 *
 * A BLOB without the magic is read as the layouts pitchlab wrote before: raw little-endian
 * float64 (8 x count bytes) or float32 (4 x count bytes), or raw bytes.  Leaf module: no
 * SQLite; blob_sql.c gives the SQL functions over it (pitchlab_series, ...). */
#ifndef PITCHLAB_BLOB_H
#define PITCHLAB_BLOB_H
#include <stddef.h>

typedef enum blob_status {
    BLOB_OK = 0,
    BLOB_E_NOMEM,      /* allocation failed */
    BLOB_E_SIZE,       /* the BLOB does not hold the number of values the caller expects */
    BLOB_E_CORRUPT,    /* a header or compressed payload that does not decode */
    BLOB_E_REF,        /* stored relative to a reference series not given, or not that one */
    BLOB_STATUS_COUNT
} blob_status;

/* Message for a status; never NULL. */
const char *blob_strerror(int status);

/* Encodes n = frames x columns derived values (row-major, columns >= 1) as a compressed
 * BLOB into a new buffer *out of *len bytes (free with free()): each column rounded to a
 * multiple of 2^e, the power of two in (M 2^-17, M 2^-16] for the column's largest magnitude
 * M (a rounding of at most 2^-17 M = 7.6e-6 M; exact for 0).  A value that is not finite is
 * stored as missing (NaN).  Returns BLOB_OK or BLOB_E_NOMEM. */
int blob_encode(const double *v, size_t n, size_t columns, unsigned char **out, size_t *len)
    __attribute__((warn_unused_result));

/* The same, stored as the difference from a reference BLOB of as many values and columns
 * written by blob_encode (ref, reflen), on the reference's grid, when that grid is at least
 * as fine as v's own; otherwise (or with no usable reference) exactly as blob_encode.  A
 * series that nearly equals another (the Newton-Euler moments beside the Lagrangian ones)
 * then costs little more than its differences.  Reading it needs the same reference bytes
 * (their hash is stored): blob_decode_ref. */
int blob_encode_ref(const double *v, size_t n, size_t columns, const void *ref, size_t reflen,
                    unsigned char **out, size_t *len) __attribute__((warn_unused_result));

/* 1 when the BLOB is stored relative to a reference (blob_encode_ref chose the difference). */
int blob_is_relative(const void *blob, size_t len);

/* blob_decode for any BLOB, with the reference a relative one needs (ignored otherwise);
 * BLOB_E_REF when it is relative and ref is NULL or not the bytes it was encoded against. */
int blob_decode_ref(const void *blob, size_t len, const void *ref, size_t reflen, size_t n, double *out)
    __attribute__((warn_unused_result));

/* A relative BLOB rewritten to stand alone (the same values, bit for bit) into a new *out;
 * BLOB_E_CORRUPT when it is not relative, BLOB_E_REF when ref is not its reference. */
int blob_resolve(const void *blob, size_t len, const void *ref, size_t reflen, unsigned char **out, size_t *outlen)
    __attribute__((warn_unused_result));

/* Decodes a BLOB of exactly n values into out[n] (doubles), whichever layout it has.
 * BLOB_E_SIZE when it holds another number of values, BLOB_E_CORRUPT when it does not
 * decode, BLOB_E_REF when it is relative (blob_decode_ref); out is then unspecified. */
int blob_decode(const void *blob, size_t len, size_t n, double *out) __attribute__((warn_unused_result));

/* The same for values that are float32 already (markers, analog channels): stored bit for
 * bit (NaN as the one quiet NaN). */
int blob_encode_f32(const float *v, size_t n, size_t columns, unsigned char **out, size_t *len)
    __attribute__((warn_unused_result));

/* Decodes n values into float32 out[n]; a legacy float64 BLOB is rounded to float32. */
int blob_decode_f32(const void *blob, size_t len, size_t n, float *out) __attribute__((warn_unused_result));

/* Bytes (one per frame: validity, camera masks): zstd; blob_decode_u8 also reads n raw bytes
 * (the layout before). */
int blob_encode_u8(const unsigned char *v, size_t n, unsigned char **out, size_t *len)
    __attribute__((warn_unused_result));
int blob_decode_u8(const void *blob, size_t len, size_t n, unsigned char *out) __attribute__((warn_unused_result));

/* The number of values a BLOB holds, or (size_t)-1 when it is none of the layouts; for a
 * BLOB without the magic, len / bytes_per_legacy_value. */
size_t blob_count(const void *blob, size_t len, size_t bytes_per_legacy_value);

/* A codec context: one zstd compression and one decompression context, kept from BLOB to
 * BLOB instead of made and freed per call (their tables allocated and cleared each time).
 * Not shared between threads: each thread (a pool worker, the reading thread) opens its
 * own.  The bytes written are the same as without one. */
typedef struct blob_ctx blob_ctx;

/* Opens a context into *out; BLOB_OK or BLOB_E_NOMEM (*out NULL).  Close with blob_ctx_close
 * (accepts NULL). */
int blob_ctx_open(blob_ctx **out) __attribute__((warn_unused_result));
void blob_ctx_close(blob_ctx *cx);

/* The functions below with a context cx (NULL: one made for the call, as without _cx). */
int blob_encode_cx(blob_ctx *cx, const double *v, size_t n, size_t columns, unsigned char **out, size_t *len)
    __attribute__((warn_unused_result));
int blob_encode_ref_cx(blob_ctx *cx, const double *v, size_t n, size_t columns, const void *ref, size_t reflen,
                       unsigned char **out, size_t *len) __attribute__((warn_unused_result));
int blob_decode_ref_cx(blob_ctx *cx, const void *blob, size_t len, const void *ref, size_t reflen, size_t n,
                       double *out) __attribute__((warn_unused_result));
int blob_resolve_cx(blob_ctx *cx, const void *blob, size_t len, const void *ref, size_t reflen, unsigned char **out,
                    size_t *outlen) __attribute__((warn_unused_result));
int blob_decode_cx(blob_ctx *cx, const void *blob, size_t len, size_t n, double *out)
    __attribute__((warn_unused_result));
int blob_encode_f32_cx(blob_ctx *cx, const float *v, size_t n, size_t columns, unsigned char **out, size_t *len)
    __attribute__((warn_unused_result));
int blob_decode_f32_cx(blob_ctx *cx, const void *blob, size_t len, size_t n, float *out)
    __attribute__((warn_unused_result));
int blob_encode_u8_cx(blob_ctx *cx, const unsigned char *v, size_t n, unsigned char **out, size_t *len)
    __attribute__((warn_unused_result));
int blob_decode_u8_cx(blob_ctx *cx, const void *blob, size_t len, size_t n, unsigned char *out)
    __attribute__((warn_unused_result));

#endif
