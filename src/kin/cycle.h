/* cycle.h - normalisation of full-rate signals to the pitch cycle.
 *
 * Implements MODEL.md section 7 ("Normalisation: FC = 0 %, MIR = 100 %, 101 samples, linear
 * in time (cubic interpolation), so MER and BR fall at their own percentages and are
 * stored ... A landmark-registered variant (piecewise linear through FC, MER, BR, MIR to
 * fixed percentages) is an option").
 *
 * Output point j of n_out (MODEL.md: n_out = 101) lies at p_j = 100 j / (n_out - 1) %.
 *   Linear in time (kin_cycle_normalise): the frame position t_j = FC + p_j / 100 (MIR - FC).
 *   Registered (kin_cycle_register): t_j is piecewise linear in p through the landmarks
 *   (0 %, FC), (P_MER, MER), (P_BR, BR), (100 %, MIR), with 0 < P_MER < P_BR < 100 fixed
 *   by the caller, so every trial's MER and BR land on the same percentages.
 * The value at a fractional frame position t is a natural cubic spline (GSL's
 * gsl_interp_cspline, computed as GSL does, bit for bit: cycle.c) through the unbroken
 * run of valid samples that contains t's two
 * bracketing frames floor(t) and floor(t) + 1.  The output is NaN when either bracketing
 * frame is invalid (non-finite), or the run holds fewer than 3 samples (too few for a
 * cubic); a t that is a whole frame needs that frame alone.  The spline's natural ends make
 * the points within a few frames of a run's end less accurate than the interior (the end
 * error decays by about 0.27 per frame), so callers get the best curves when valid data
 * extend a little beyond FC and MIR.
 */
#ifndef PITCHLAB_KIN_CYCLE_H
#define PITCHLAB_KIN_CYCLE_H
#include <stddef.h>

typedef enum {
    KIN_CYCLE_OK = 0,
    KIN_CYCLE_EINVAL, /* NULL pointer, n = 0 or n_out < 2 */
    KIN_CYCLE_EORDER, /* events not FC <= MER <= BR <= MIR with FC < MIR, or MIR >= n */
    KIN_CYCLE_EPCT,   /* registration percentages not 0 < P_MER < P_BR < 100 */
    KIN_CYCLE_ENOMEM, /* allocation failed */
    KIN_CYCLE_ECOUNT  /* number of codes; not an error */
} kin_cycle_status;

/* Event frames, 0-based within the trial. */
typedef struct {
    size_t fc, mer, br, mir;
} kin_cycle_events;

/* Message for a status code; never NULL. */
const char *kin_cycle_strerror(int status);

/* The percentages of the cycle at which MER and BR fall, 100 (frame - FC) / (MIR - FC);
 * either output may be NULL.  Needs FC <= MER <= BR <= MIR and FC < MIR. */
int kin_cycle_event_pct(const kin_cycle_events *ev, double *pct_mer, double *pct_br)
    __attribute__((warn_unused_result));

/* Normalises x[0..n-1] linearly in time from FC to MIR into out[0..n_out-1] (owned by the
 * caller).  A NaN in out is an invalid point by the rule above, not an error. */
int kin_cycle_normalise(const double *x, size_t n, const kin_cycle_events *ev, double *out,
                        size_t n_out) __attribute__((warn_unused_result));

/* The landmark-registered variant: MER is placed at pct_mer and BR at pct_br. */
int kin_cycle_register(const double *x, size_t n, const kin_cycle_events *ev, double pct_mer,
                       double pct_br, double *out, size_t n_out)
    __attribute__((warn_unused_result));

/* A workspace for many signals (the columns of a trial): the spline's factorisation, which
 * depends on the sample positions alone, is computed once and kept, and no call allocates
 * unless a run is longer than any before.  Not shared between threads.  NULL when out of
 * memory; kin_cycle_ws_free accepts NULL. */
typedef struct kin_cycle_ws kin_cycle_ws;
kin_cycle_ws *kin_cycle_ws_alloc(void);
void kin_cycle_ws_free(kin_cycle_ws *ws);

/* kin_cycle_normalise and kin_cycle_register with a workspace (the same values, bit for
 * bit); KIN_CYCLE_EINVAL for a NULL ws. */
int kin_cycle_normalise_ws(kin_cycle_ws *ws, const double *x, size_t n, const kin_cycle_events *ev, double *out,
                           size_t n_out) __attribute__((warn_unused_result));
int kin_cycle_register_ws(kin_cycle_ws *ws, const double *x, size_t n, const kin_cycle_events *ev, double pct_mer,
                          double pct_br, double *out, size_t n_out) __attribute__((warn_unused_result));

#endif
