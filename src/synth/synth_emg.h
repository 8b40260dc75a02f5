/* synth_emg.h - synthetic EMG consistent with the model's muscle forces
 * (`pitchlab synth --emg`; MODEL.md 5 for the elements, MODEL.md 8 for how the channels are
 * read back).
 *
 * From a trial's ground truth (q, qdot, qddot at the point rate, segment lengths, masses,
 * GHJC and the trial-mean shoulder landmarks) the four-cylinder arm of MODEL.md 4-5 is
 * built with MODEL.md 5's pre-calibration muscle laws, and dyn_lagrange_muscles gives each
 * element's tension F(t) per frame (dyn_lagrange_inverse's tension, without the energies).
 * The activation of the biceps, triceps, deltoid and pectoralis major is the tension placed
 * within the range it spans over the trial:
 *     a(t) = tonic + (1 - tonic) * (F(t) - F_lo) / (F_hi - F_lo),
 * F_lo and F_hi the least and greatest tension of the element over the trial's frames, so
 * the most tensed instant is full activation and the least tensed one tonic activity (the
 * pitch is its own reference contraction, "peak dynamic" normalisation; a tension that
 * moves by less than 1e-6 F_max, F_max = sigma PCSA, is constant and gives tonic alone).
 * a(t) is an affine image of F(t), so any Pearson r against the force is r against a.
 *   Why not force / F_max clipped: MODEL.md 5's uncalibrated elements are springs about
 * their rest lengths, and the deltoid is shorter than its rest length in every posture of
 * a pitch (its tension stays negative: the springs push), so a clipped ratio would be a
 * constant floor; the biceps and triceps stay stretched and above F_max.  Ranges fixed by
 * the anatomy (the tensions at the shortest and longest lengths the attachments allow)
 * leave the shoulder muscles' activations within a quarter of [0, 1], where the carrier's
 * sampling error (below) drowns them (r about 0.6-0.9).  The trial's own range uses the
 * whole of [tonic, 1]; the price is that amplitudes do not compare between trials, which
 * EMG does not promise without an MVC trial either.
 *   What the channels look like: with these uncalibrated elements a channel follows its
 * element's length more than the phase of the throw.  The biceps is loudest with the
 * elbow extended (acceleration and deceleration) and the pectoralis major from the late
 * stride through acceleration, as EMG studies of pitching report; the triceps is loudest
 * with the elbow flexed (before the stride and through cocking), falling as it shortens
 * from MER to release, and the deltoid with the arm low before the stride.  Calibrated
 * muscle sets (MODEL.md 8) are what would move them toward measured EMG.
 *
 * The activation is interpolated linearly to the analog rate (analog sample k lies at
 * k / (spf rate) s, on the same clock as the point frames) and multiplies a zero-mean,
 * unit-variance Gaussian carrier scaled by `volts`:
 *     emg_k = volts * a(t_k) * n_k.
 * E[emg_k^2] = (volts a)^2, so rectification and a moving RMS (src/sim/emg.h) recover
 * volts * a(t), smoothed by the window, with a relative sampling error of about
 * 1 / sqrt(2 w) for a window of w samples (the RMS of w squared unit normals).
 *
 * Leaf module: no allocation, no printing, no global state; every function is a pure
 * function of its arguments (the carrier of a seed is reproducible on every platform with
 * IEEE double and the same libm). */
#ifndef PITCHLAB_SYNTH_EMG_H
#define PITCHLAB_SYNTH_EMG_H

#include <stddef.h>
#include <stdint.h>

#define SYNTH_EMG_WUR __attribute__((warn_unused_result))

/* The channels, in this order (the first four elements of the DYN_ARM_* muscle order). */
enum { SYNTH_EMG_BICEPS = 0, SYNTH_EMG_TRICEPS, SYNTH_EMG_DELTOID, SYNTH_EMG_PEC_MAJOR, SYNTH_EMG_NCHANNEL };

/* Elements of the arm model (the four above and the infraspinatus, which the model needs
 * and no channel records). */
#define SYNTH_EMG_NMUSCLE 5

typedef enum synth_emg_status {
    SYNTH_EMG_OK = 0,
    SYNTH_EMG_E_ARG,      /* NULL pointer, zero frames or spf, rate <= 0, stride too small */
    SYNTH_EMG_E_RANGE,    /* a parameter or input outside its range, or not finite */
    SYNTH_EMG_E_MODEL,    /* the arm model refused the parameters (dyn_model_arm_build) */
    SYNTH_EMG_E_DYNAMICS, /* an element's length failed at a frame (dyn_lagrange_muscles) */
    SYNTH_EMG_NSTATUS     /* number of codes; not a code */
} synth_emg_status;

/* Static, never NULL English message for a synth_emg_status (unknown codes say so). */
const char *synth_emg_strerror(int code);

/* Constants of the model and of the signal.  The muscle numbers are MODEL.md 5's defaults
 * as the database seeds them (schema/002_model_param.sql, 005_dynamics.sql), because a
 * synthetic cohort is generated before any database exists. */
typedef struct synth_emg_params {
    double pcsa_cm2[SYNTH_EMG_NMUSCLE]; /* Holzbaur et al.: 8.2, 40.0, 25.0, 15.9, 11.9 */
    double rest_m[SYNTH_EMG_NMUSCLE];   /* 0.270, 0.270, 0.181, 0.202, 0.140 */
    double rest_reference_m;   /* rest lengths are scaled by L4 / this (0.30; 0: unscaled) */
    double sigma_n_cm2;        /* specific tension (35): F_max = sigma PCSA */
    double passive_strain;     /* K1 = F_max / (this x rest) (0.5) */
    double active_strain;      /* K2 = F_max / (this x rest) (0.1) */
    double vmax_rest_per_s;    /* v_max in rest lengths per second (10) */
    double hill_short, hill_len_max, hill_len; /* 0.25, 1.8, 0.17 */
    double biceps_insertion;   /* m distal of the EJC (0.02) */
    double triceps_insertion;  /* m proximal of the EJC (0.02) */
    double deltoid_lateral;    /* m (0.01) */
    double deltoid_fraction;   /* of L4 below the GHJC (0.45) */
    double pec_anterior;       /* m (0.01) */
    double pec_fraction;       /* of L4 below the GHJC (0.15) */
    double infra_origin_offset[3]; /* added to RSAA, trunk frame (-0.01, 0.08, -0.05) */
    double infra_insertion[3];     /* humerus frame (-0.018, -0.018, 0) */
    double gravity;            /* m/s^2 (9.81) */
    double tonic;              /* activation floor, 0 <= tonic < 1 (0.05) */
    double volts;              /* carrier SD at full activation, V, > 0 (1.5e-3) */
} synth_emg_params;

/* Fills *p with the defaults named above. */
void synth_emg_params_default(synth_emg_params *p);

/* One trial's truth, right-handed image, throw along lab +X (the synthesizer's frame, so
 * the arm's heading frame is the lab).  Borrowed: nothing is copied or kept. */
typedef struct synth_emg_truth {
    size_t n_frames;           /* >= 1 */
    double rate_hz;            /* point rate, > 0 */
    const double *q;           /* n_frames x 13, MODEL.md 3 order (m, rad) */
    const double *qdot;        /* n_frames x 13 (m/s, rad/s) */
    const double *qddot;       /* n_frames x 13, or NULL: central differences of qdot
                                * (one-sided at the ends).  The tensions do not depend on
                                * it (they are functions of l and ldot); given, it must
                                * be finite, as the motion's. */
    double L[8];               /* L1..L8, m, > 0 */
    double mass_kg[4];         /* trunk, upper arm, forearm, hand, > 0 */
    double ghjc[3];            /* trunk frame, m */
    double rsac[3], clav[3], rsaa[3]; /* trial-mean landmarks, trunk frame, m */
} synth_emg_truth;

/* Per frame f and channel m (n_frames x SYNTH_EMG_NCHANNEL, row-major): activation[f * 4 +
 * m] = a(t_f) by the rule of the file comment and, when force is not NULL, force[f * 4 + m]
 * = the element's tension F (N).
 * Returns SYNTH_EMG_E_ARG, _E_RANGE, _E_MODEL or _E_DYNAMICS as listed in the enum; the
 * outputs are then unspecified. */
SYNTH_EMG_WUR int synth_emg_activation(const synth_emg_params *p, const synth_emg_truth *tr,
                                       double *activation, double *force);

/* Writes the four EMG channels (V) into an analog block of n_frames * spf samples of
 * `stride` channels each: analog[k * stride + first + m] = volts * a(t_k) * n_k for analog
 * sample k and channel m, a(t_k) interpolated linearly between the frames around t_k
 * (held after the last frame), n_k from a Gaussian stream of its own per channel seeded by
 * `seed`.  Channels other than first .. first + 3 are not touched.  Same error returns as
 * synth_emg_activation (and SYNTH_EMG_E_ARG for spf 0 or first + 4 > stride); on error the
 * four channels are unspecified. */
SYNTH_EMG_WUR int synth_emg_write(const synth_emg_params *p, const synth_emg_truth *tr, size_t spf,
                                  uint64_t seed, float *analog, size_t stride, size_t first);

#endif
