/* filter.h - Butterworth low-pass filter, zero-lag (forward-backward), for marker
 * coordinates and other sampled signals.
 *
 * Implements MODEL.md section 6 ("4th-order zero-lag Butterworth low-pass (2nd order run
 * forward and backward), cutoff 15 Hz, edge handling by reflection padding").  The filter
 * is designed here from the analog Butterworth poles (GSL has no IIR design): the poles of
 * order N lie on a circle of radius Omega_c, the analog cutoff is prewarped,
 * Omega = 2 fs tan(pi f / fs), and the bilinear transform s = 2 fs (z - 1) / (z + 1) maps
 * each conjugate pole pair to one second-order section (and the real pole of an odd order
 * to one first-order section).  Every section has unit gain at DC.
 *
 * Terms used below:
 *   order N     the order of ONE pass.  MODEL.md's default "4th-order zero-lag" filter is
 *               N = 2: the forward and the backward pass together have order 2N = 4.
 *   |H1(f)|     the magnitude of one pass, |H1| = 1 / sqrt(1 + (tan(pi f/fs) /
 *               tan(pi fd/fs))^(2N)), fd the design cutoff of one pass.
 *   |H(f)|      the magnitude of the whole zero-lag filter, |H| = |H1|^2; its phase is zero.
 *   cutoff      with KIN_FILTER_CUTOFF_ZERO_LAG (the default rule) the cutoff f_c is where the
 *               WHOLE filter is -3 dB: |H(f_c)| = 1/sqrt(2).  The single-pass design cutoff
 *               is then moved up so that tan(pi fd/fs) = tan(pi f_c/fs) / C with
 *               C = (sqrt(2) - 1)^(1/(2N)) (Winter's correction; C = 0.802 for N = 2).
 *               With KIN_FILTER_CUTOFF_PER_PASS each pass is -3 dB at f_c (fd = f_c) and the
 *               whole filter is -6 dB there, as in programs that apply no correction.
 *
 * Edges and gaps: a signal is filtered one valid run at a time.  Each run is extended at
 * both ends by odd reflection (x[-k] = 2 x[0] - x[k], which continues the slope, so a
 * ramp passes unchanged) of P samples, P = kin_filter_pad_length(): the number of samples
 * after which the slowest pole's impulse response has decayed below 1e-4 of its start,
 * P = max(3 N, ceil(ln(1e-4) / ln(r_max))), r_max the largest digital pole radius (so P
 * grows with the order and as the cutoff falls relative to the rate); the section
 * states are started at the steady state of the first padded sample, so the padding's own
 * start-up transient is small as well.  A run shorter than P + 1 samples cannot be
 * reflected by P samples; it is not filtered but marked invalid (set to NaN, mask 0) and
 * counted, because raw samples mixed into a filtered signal would bypass the filter.
 * Cutoff 0 turns filtering off: the signal is returned unchanged, except that invalid
 * samples are set to NaN as always.
 */
#ifndef PITCHLAB_KIN_FILTER_H
#define PITCHLAB_KIN_FILTER_H
#include <stddef.h>

#define KIN_FILTER_MAX_ORDER 10 /* beyond this the single-section precision is not tested */

typedef enum {
    KIN_FILTER_OK = 0,
    KIN_FILTER_EINVAL,   /* NULL pointer or size 0 where data is required */
    KIN_FILTER_EORDER,   /* order outside 1..KIN_FILTER_MAX_ORDER */
    KIN_FILTER_ECUTOFF,  /* cutoff negative, not finite, or not below the Nyquist frequency */
    KIN_FILTER_ERATE,    /* sampling rate not positive and finite */
    KIN_FILTER_ERULE,    /* unknown cutoff rule */
    KIN_FILTER_ERANGE,   /* section index or frequency out of range */
    KIN_FILTER_ENOMEM,   /* allocation failed or the size would overflow */
    KIN_FILTER_ECOUNT    /* number of codes; not an error */
} kin_filter_status;

typedef enum {
    KIN_FILTER_CUTOFF_ZERO_LAG = 0, /* the forward-backward filter is -3 dB at the cutoff */
    KIN_FILTER_CUTOFF_PER_PASS = 1  /* each pass is -3 dB at the cutoff (-6 dB in total) */
} kin_filter_cutoff_rule;

/* Counts from one kin_filter_run / kin_filter_run_xyz call (runs of valid samples). */
typedef struct {
    size_t runs_filtered;  /* valid runs that were filtered */
    size_t runs_dropped;   /* valid runs shorter than pad length + 1, now invalid */
    size_t frames_dropped; /* samples in the dropped runs */
} kin_filter_stats;

typedef struct kin_filter kin_filter;

/* Message for a status code; never NULL. */
const char *kin_filter_strerror(int status);

/* Designs the filter: order N of one pass, cutoff in Hz (0 = off), sampling rate in Hz and
 * the cutoff rule above.  On success *out owns a new handle (free with kin_filter_free);
 * on failure *out is NULL.  The handle holds a work buffer that kin_filter_run grows, so one
 * handle must not be used by two threads at once. */
int kin_filter_alloc(kin_filter **out, size_t order, double cutoff_hz, double rate_hz,
                   kin_filter_cutoff_rule rule) __attribute__((warn_unused_result));

/* Frees the handle; NULL is allowed. */
void kin_filter_free(kin_filter *f);

/* Number of second-order (or, for the last one of an odd order, first-order) sections;
 * 0 when the filter is off. */
size_t kin_filter_sections(const kin_filter *f);

/* Copies section i's coefficients, normalised to a[0] = 1: y = b0 x + b1 x' + b2 x'' -
 * a1 y' - a2 y''.  A first-order section has b[2] = a[2] = 0. */
int kin_filter_section(const kin_filter *f, size_t i, double b[3], double a[3])
    __attribute__((warn_unused_result));

/* Magnitude of ONE pass at f_hz (0 <= f_hz <= rate/2), evaluated from the section
 * coefficients (not from the design formula), so tests can compare it with the formula.
 * The zero-lag filter's magnitude is its square.  1 when the filter is off. */
int kin_filter_gain(const kin_filter *f, double f_hz, double *gain)
    __attribute__((warn_unused_result));

/* Reflection pad length P of the rule in the file comment (0 when off). */
size_t kin_filter_pad_length(const kin_filter *f);

/* Filters x[0..n-1] in place, zero-lag, one valid run at a time.  A sample is valid when
 * valid[i] != 0 (valid may be NULL: all valid) and x[i] is finite; on return every invalid
 * sample is NaN, valid[] (when given) is 0 there and dropped runs are invalid as well.
 * stats may be NULL. */
int kin_filter_run(kin_filter *f, double *x, unsigned char *valid, size_t n,
                 kin_filter_stats *stats) __attribute__((warn_unused_result));

/* The same for n frames of xyz triplets (flat row-major, 3 n doubles) with one validity
 * per frame; a frame is valid when valid[i] != 0 and all three coordinates are finite. */
int kin_filter_run_xyz(kin_filter *f, double *xyz, unsigned char *valid, size_t n,
                     kin_filter_stats *stats) __attribute__((warn_unused_result));

/* kin_filter_run_xyz on each of count signals xyz[g] (n frames each) with its own validity
 * valid[g] (an entry may be NULL: all valid) and stats[g] (stats may be NULL); count at most
 * KIN_FILTER_MANY_MAX.  The results are bit for bit those of the calls one by one; signals valid
 * at the same frames are filtered side by side (filter.c), which is faster.  On an error some
 * signals may be filtered and others not. */
#define KIN_FILTER_MANY_MAX 64
int kin_filter_run_xyz_many(kin_filter *f, double *const *xyz, unsigned char *const *valid, size_t count, size_t n,
                            kin_filter_stats *stats) __attribute__((warn_unused_result));

#endif
