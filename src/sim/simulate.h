/* simulate.h - forward simulation of a measured trial (MODEL.md 8; the dissertation's
 * elbow validation, 5.1.1, Tables 14 and 16).
 *
 * Drives dyn_forward (src/dyn/forward.h) over a measured time base: chosen coordinates are
 * free, some are locked at their initial value, every other coordinate is prescribed from
 * the measured trajectory.  The prescribed motion between frames is the natural cubic
 * spline through the measured samples (GSL cspline), with its first and second
 * derivatives as velocity and acceleration, so q, qdot and qddot stay consistent and the
 * right-hand side is continuous.  A hand-held load (the validation tasks' 5-20 lb weight)
 * is the mass of a point body of the model (the arm's DYN_MODEL_ARM_BALL at the hand's end).
 *
 * Phase switches: a muscle's constants may change once a coordinate reaches a threshold
 * (the dissertation switched the biceps and triceps constants once elbow flexion passed
 * 2.3 rad).  A switch fires at the first time at which its condition holds (including the
 * start) and stays on; that time is bracketed to within switch_tol (regula falsi with
 * the Illinois modification on the coordinate's distance to the threshold, safeguarded by
 * bisection), and the integration restarted there with the new constants.  Several
 * switches may fire in one frame interval; they are applied in time order.
 *
 * Agreement per free coordinate: Pearson r and the root-mean-square error between the
 * simulated and measured angles over all frames (Tables 14 and 16).
 *
 * The module holds no state between calls and never prints.  GSL's default error handler
 * aborts: the program installs its own (forward.h). */
#ifndef PITCHLAB_SIM_SIMULATE_H
#define PITCHLAB_SIM_SIMULATE_H

#include <stddef.h>

#include "dyn/forward.h"
#include "dyn/model.h"

#define SIM_SIMULATE_MAX_SWITCHES 8

typedef enum {
    SIM_SIMULATE_OK = 0,
    SIM_SIMULATE_EINVAL,     /* NULL pointer, non-finite number, bad option */
    SIM_SIMULATE_ENOMEM,
    SIM_SIMULATE_EMODEL,     /* the model fails dyn_model_check or cannot be integrated */
    SIM_SIMULATE_ECONFLICT,  /* a coordinate both free and locked */
    SIM_SIMULATE_ENOFREE,    /* no free coordinate */
    SIM_SIMULATE_EMASS,      /* a negative or non-finite load mass */
    SIM_SIMULATE_ELOAD,      /* the load body does not exist or is not a point body */
    SIM_SIMULATE_ETIME,      /* fewer than 3 frames, or times not strictly increasing */
    SIM_SIMULATE_ESWITCH,    /* a switch names a missing muscle or coordinate, or an invalid law */
    SIM_SIMULATE_ESINGULAR,  /* the free coordinates' mass matrix is not positive definite */
    SIM_SIMULATE_EDIVERGE,   /* step size underflow / step limit, or a free speed above max_speed */
    SIM_SIMULATE_NSTATUS
} sim_simulate_status;

/* Muscle `muscle` takes `law` from the first time at which coordinate `coord` is
 * >= threshold (rising != 0) or <= threshold (rising == 0). */
typedef struct {
    size_t muscle;
    size_t coord;
    double threshold;   /* rad for angles, m for translations */
    int rising;
    dyn_muscle_law law;
} sim_simulate_switch;

typedef struct {
    const unsigned char *free_mask;   /* ncoord entries, != 0 = free; required */
    const unsigned char *locked_mask; /* ncoord entries or NULL (nothing locked) */
    int load_body;                    /* point body carrying the load, or -1 for none */
    double load_mass;                 /* kg (>= 0): replaces that body's mass */
    const double *q0, *qdot0;         /* initial state (ncoord each), or NULL: q from the
                                         first measured frame, qdot of free coordinates the
                                         natural spline's slope there (a rough estimate: its
                                         end condition; give qdot0 when the start is known,
                                         e.g. at rest).  Locked coordinates start at q0 with
                                         zero velocity; prescribed ones follow the
                                         measurement whatever q0 says. */
    size_t nswitch;                   /* <= SIM_SIMULATE_MAX_SWITCHES */
    const sim_simulate_switch *switches;
    dyn_forward_opts ode;             /* stepper, first step, tolerances, step limit */
    double switch_tol;                /* s, > 0: switch times are located to within it */
    double max_speed;                 /* a free coordinate's |qdot| above it is divergence;
                                         0 = no such check */
} sim_simulate_config;

typedef struct {
    size_t ncoord, nframe;
    size_t nframe_done;                       /* frames written to q_sim (nframe on success) */
    int forward_status;                       /* dyn_forward status behind a failure, else 0 */
    double pearson_r[DYN_MODEL_MAX_COORDS];         /* per free coordinate; NaN elsewhere and when a
                                                 series is constant */
    double rms[DYN_MODEL_MAX_COORDS];               /* rad (m); NaN for coordinates not free */
    double switch_time[SIM_SIMULATE_MAX_SWITCHES];     /* s; NaN for a switch that never fired */
    dyn_forward_opts ode;                     /* the tolerances used, to store beside results */
    double switch_tol;
} sim_simulate_report;

/* Message for a status code; never NULL. */
const char *sim_simulate_strerror(int status);

/* Simulates the trial.  t: nframe strictly increasing times (s); q_meas: nframe x ncoord
 * measured coordinates (row-major, finite).  Writes the simulated full state at every
 * frame to q_sim (nframe x ncoord, caller-owned; frame 0 is the initial state) and, when
 * not NULL, the velocities to qdot_sim; fills *rep (its statistics only on success).
 * *m is not changed: the load and switches act on a copy.  On SIM_SIMULATE_EDIVERGE,
 * SIM_SIMULATE_ESINGULAR or SIM_SIMULATE_EMODEL during the run, rep->nframe_done frames are valid and
 * rep->forward_status says what dyn_forward reported.  Success does not promise that the
 * simulated motion resembles the measured one: that is what r and RMS report. */
__attribute__((warn_unused_result))
int sim_simulate_run(const dyn_model *m, const sim_simulate_config *cfg, const double *t, size_t nframe,
            const double *q_meas, double *q_sim, double *qdot_sim, sim_simulate_report *rep);

/* Pearson r and RMS difference of two series of n values (a simulated and a measured
 * one), pairs with a non-finite member skipped.  *r is NaN when fewer than 2 pairs remain
 * or either series is constant; *rms is NaN with no pair.  Returns SIM_SIMULATE_EINVAL for NULL. */
__attribute__((warn_unused_result))
int sim_simulate_agreement(const double *a, const double *b, size_t n, size_t stride, double *r,
                  double *rms);

#endif
