/* muscle.h - the constitutive law of pitchlab's muscle elements (MODEL.md 5).
 *
 * Each element is two linear springs (K1, K2 with rest lengths E1, E2) and a dashpot (mu)
 * in parallel along a straight line; the dashpot is scaled by a Hill-type force-velocity
 * factor alpha(ldot).  The geometry (where the line runs, l(q) and dl/dq) belongs to the
 * mechanism (model.h, lagrange.h); this module only turns a length and a lengthening
 * velocity into a tension.  Nothing here holds state. */
#ifndef PITCHLAB_DYN_MUSCLE_H
#define PITCHLAB_DYN_MUSCLE_H

#include <stddef.h>

typedef enum {
    DYN_MUSCLE_OK = 0,
    DYN_MUSCLE_EINVAL,    /* a NULL pointer or a non-finite input */
    DYN_MUSCLE_ERANGE,    /* an input outside its physical range (negative PCSA, ...) */
    DYN_MUSCLE_NSTATUS
} dyn_muscle_status;

/* Constants of one element.  All lengths in m, stiffnesses in N/m, mu in N s/m. */
typedef struct {
    double k1, e1;       /* passive spring and its rest length */
    double k2, e2;       /* second spring and its rest length */
    double mu;           /* dashpot */
    int hill;            /* 0: alpha = 1 (a plain linear dashpot); else the Hill factor */
    double vmax;         /* m/s, the shortening speed at which alpha reaches 0 (hill only) */
    double hill_short;   /* shortening curvature, MODEL.md 5 default 0.25 */
    double hill_len_max; /* lengthening plateau, MODEL.md 5 default 1.8 */
    double hill_len;     /* lengthening curvature, MODEL.md 5 default 0.17 */
} dyn_muscle_law;

/* The inputs of MODEL.md 5's pre-calibration defaults; every number is a parameter. */
typedef struct {
    double pcsa_cm2;          /* physiological cross-section, cm^2 */
    double rest_length;       /* m, already scaled to the subject */
    double sigma_n_cm2;       /* specific tension, N/cm^2 (default 35) */
    double passive_strain;    /* K1 reaches F_max at this strain (default 0.5) */
    double active_strain;     /* K2 reaches F_max at this strain (default 0.1) */
    double vmax_rest_per_s;   /* v_max in rest lengths per second (default 10) */
    double hill_short, hill_len_max, hill_len; /* Hill shape constants (0.25, 1.8, 0.17) */
} dyn_muscle_default_in;

/* Message for a status code; never NULL (unknown codes get a generic message). */
const char *dyn_muscle_strerror(int status);

/* Fills *out with MODEL.md 5's defaults: F_max = sigma PCSA, E1 = E2 = rest length,
 * K1 = F_max / (passive_strain rest), K2 = F_max / (active_strain rest),
 * v_max = vmax_rest_per_s rest, mu = F_max / v_max, Hill factor on.
 * Returns DYN_MUSCLE_EINVAL for NULL or non-finite input, DYN_MUSCLE_ERANGE for a
 * non-positive rest length, strain or speed or a negative PCSA or sigma; *out is untouched
 * on error. */
__attribute__((warn_unused_result))
int dyn_muscle_defaults(const dyn_muscle_default_in *in, dyn_muscle_law *out);

/* The force-velocity factor at lengthening velocity ldot (m/s; negative = shortening):
 * 1 when law->hill is 0; else with v' = |ldot| / vmax, shortening
 * (1 - v') / (1 + v' / hill_short) for v' <= 1 and 0 beyond, lengthening
 * hill_len_max - (hill_len_max - 1) / (1 + v' / hill_len).  Continuous at 0, where it is 1.
 * The law must have passed dyn_muscle_check. */
double dyn_muscle_alpha(const dyn_muscle_law *law, double ldot);

/* Tension (N, positive pulls the ends together) at length l and velocity ldot:
 * K1 (l - E1) + K2 (l - E2) + alpha(ldot) mu ldot.  The spring part alone goes to *spring
 * and the dashpot part to *damper when those are not NULL. */
double dyn_muscle_tension(const dyn_muscle_law *law, double l, double ldot, double *spring,
                          double *damper);

/* Spring energy 1/2 K1 (l - E1)^2 + 1/2 K2 (l - E2)^2 (J). */
double dyn_muscle_energy(const dyn_muscle_law *law, double l);

/* Returns DYN_MUSCLE_OK when every constant is finite, stiffnesses, rest lengths and mu are
 * >= 0 and, with the Hill factor on, vmax and the shape constants are > 0; else
 * DYN_MUSCLE_EINVAL (NULL, non-finite) or DYN_MUSCLE_ERANGE. */
__attribute__((warn_unused_result))
int dyn_muscle_check(const dyn_muscle_law *law);

#endif
