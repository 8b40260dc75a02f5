/* emg.h - EMG processing and EMG-based muscle moments (MODEL.md 8; the dissertation's
 * 4.4.1 and Tables 15, 17 and 19).
 *
 * The chain from a C3D analog channel to a muscle moment:
 *   volts      v = (raw - offset) x scale x gen_scale    (the C3D reader already applies
 *                                                         this; kept for raw sources)
 *   rectify    |v|
 *   moving RMS a centred window of w samples (default SIM_EMG_DEFAULT_WINDOW = 30, the
 *              dissertation's): sample k covers k - floor(w/2) .. k - floor(w/2) + w - 1;
 *              near the ends the window is cut to the samples that exist and the mean is
 *              over those (no padding, so no invented signal)
 *   resample   to the point rate: analog sample k belongs to frame floor(k / spf) (spf
 *              analog samples per point frame, as C3D stores them); a frame's value is
 *              the mean of its spf envelope samples - the envelope averaged over the
 *              frame's duration, which keeps its area
 *   normalise  by the maximum of the same envelope over an MVC trial
 *   moment     Marras-type: F = a x gain x PCSA x f_length(l / l_rest) x f_velocity(ldot),
 *              a = EMG / EMG_max, and the generalized force Q = -F x dl/dq, the sign
 *              convention of dyn_lagrange_result.muscle_q (a tension shortening the
 *              element drives the coordinates that shorten it)
 *       f_length(x)   = exp(-(x - 1)^2 / gamma)    (Thelen 2003's Gaussian; gamma = 0.45)
 *       f_velocity    = MODEL.md 5's Hill factor alpha(ldot): with v' = |ldot| / v_max,
 *                       shortening (1 - v') / (1 + v' / c_short) for v' <= 1, else 0;
 *                       lengthening c_max - (c_max - 1) / (1 + v' / c_len)
 *   agreement  Pearson r between two series, pairs with a NaN skipped.
 *
 * Input and output arrays may be the same array for the element-wise functions.  No
 * state; nothing here prints. */
#ifndef PITCHLAB_SIM_EMG_H
#define PITCHLAB_SIM_EMG_H

#include <stddef.h>

#define SIM_EMG_DEFAULT_WINDOW 30

typedef enum {
    SIM_EMG_OK = 0,
    SIM_EMG_EINVAL,      /* NULL pointer, n = 0, or a non-finite parameter */
    SIM_EMG_EWINDOW,     /* RMS window of 0 samples or longer than the trial */
    SIM_EMG_ESHORT,      /* fewer analog samples than the frames to resample need */
    SIM_EMG_ERANGE,      /* a parameter outside its range (MVC maximum <= 0, gamma <= 0, ...) */
    SIM_EMG_EEMPTY,      /* no finite sample (an MVC maximum of nothing) */
    SIM_EMG_EDEGENERATE, /* Pearson r: fewer than 2 finite pairs, or a constant series */
    SIM_EMG_ENOMEM,
    SIM_EMG_NSTATUS
} sim_emg_status;

/* Marras-type moment parameters (all stored with the results). */
typedef struct {
    double gain;        /* N/cm^2: force per cm^2 of PCSA at full activation */
    double pcsa_cm2;    /* cm^2 */
    double rest_length; /* m */
    double gamma;       /* f_length width (0.45) */
    double vmax;        /* m/s, the shortening speed at which f_velocity reaches 0 */
    double c_short, c_max, c_len; /* Hill shape: 0.25, 1.8, 0.17 (MODEL.md 5) */
} sim_emg_moment_param;

/* Message for a status code; never NULL. */
const char *sim_emg_strerror(int status);

/* out[i] = (raw[i] - offset) * scale * gen_scale. */
__attribute__((warn_unused_result))
int sim_emg_volts(const double *raw, size_t n, double offset, double scale, double gen_scale,
              double *out);

/* out[i] = |in[i]| (NaN stays NaN). */
__attribute__((warn_unused_result))
int sim_emg_rectify(const double *in, size_t n, double *out);

/* Centred moving RMS with window `window` as in the file comment; non-finite samples are
 * left out of each window's mean (a window with none finite gives NaN).  in and out must
 * not overlap.  SIM_EMG_EWINDOW for window 0 or window > n. */
__attribute__((warn_unused_result))
int sim_emg_moving_rms(const double *in, size_t n, size_t window, double *out);

/* Frame means: out[f] = mean of in[f spf .. f spf + spf - 1] over the finite samples (NaN
 * when none), f < nframe.  SIM_EMG_ESHORT when nanalog < nframe * spf; SIM_EMG_EINVAL for spf 0. */
__attribute__((warn_unused_result))
int sim_emg_resample(const double *in, size_t nanalog, size_t spf, size_t nframe, double *out);

/* Largest finite value (the MVC trial's envelope maximum).  SIM_EMG_EEMPTY with none. */
__attribute__((warn_unused_result))
int sim_emg_max(const double *in, size_t n, double *max);

/* out[i] = in[i] / mvc_max; SIM_EMG_ERANGE unless mvc_max > 0 and finite. */
__attribute__((warn_unused_result))
int sim_emg_normalise(const double *in, size_t n, double mvc_max, double *out);

/* The processing chain above, volts through resampling: raw analog samples to the frame
 * envelope (nframe values).  Works in a buffer it allocates (SIM_EMG_ENOMEM if that fails). */
__attribute__((warn_unused_result))
int sim_emg_envelope(const double *raw, size_t nanalog, double offset, double scale,
                 double gen_scale, size_t window, size_t spf, size_t nframe, double *out);

/* f_length, f_velocity and the generalized force of one element at one frame:
 * activation a (EMG / EMG_max, >= 0; NaN propagates), length l (m, > 0), lengthening
 * velocity ldot (m/s) and moment arm dl/dq.  *force (may be NULL) receives F.
 * SIM_EMG_ERANGE for gain, PCSA < 0, rest length, gamma, vmax or shape constants <= 0,
 * c_max < 1, l <= 0. */
__attribute__((warn_unused_result))
int sim_emg_moment(const sim_emg_moment_param *p, double a, double l, double ldot, double moment_arm,
               double *q, double *force);

/* The two shape factors alone: f_length at length l (m) and f_velocity at lengthening
 * velocity ldot (m/s, negative shortening), as in the file comment.  p must be non-NULL
 * and is not validated here (emg_moment validates it); both are pure functions. */
double sim_emg_f_length(const sim_emg_moment_param *p, double l);
double sim_emg_f_velocity(const sim_emg_moment_param *p, double ldot);

/* Pearson r of x and y over the pairs where both are finite; *npair (may be NULL) gets
 * their number.  SIM_EMG_EDEGENERATE when fewer than 2 pairs or a series is constant there
 * (*r is then NaN). */
__attribute__((warn_unused_result))
int sim_emg_pearson(const double *x, const double *y, size_t n, double *r, size_t *npair);

#endif
