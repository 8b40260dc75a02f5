/* forward.h - forward dynamics of a dyn_model with GSL's adaptive ODE drivers (MODEL.md 8).
 *
 * Integrates M(q) qddot = Q_applied - h(q, qdot) (lagrange.h: h holds the velocity-product,
 * gravity and muscle terms) for the coordinates marked free, while every other coordinate
 * is locked at its initial value (zero velocity and acceleration) or, with a prescribe
 * callback, follows a given motion.  The free accelerations solve
 *     M_ff qddot_f = Q_applied,f - h_f - M_fp qddot_p
 * by Cholesky factorisation at every right-hand-side evaluation.  The step type and the
 * tolerances are inputs (GSL's gsl_odeiv2_driver, error control on q and qdot together).
 *
 * GSL's default error handler aborts; the program (or test) installs its own, since this
 * module reports every failure through its status codes. */
#ifndef PITCHLAB_DYN_FORWARD_H
#define PITCHLAB_DYN_FORWARD_H

#include <stddef.h>

#include "dyn/model.h"

typedef enum {
    DYN_FORWARD_OK = 0,
    DYN_FORWARD_EINVAL,    /* NULL pointer, non-finite number, bad option */
    DYN_FORWARD_EMODEL,    /* the model fails dyn_model_check, has a moving joint centre
                          (offset_rate / offset_accel not 0), or cannot be evaluated */
    DYN_FORWARD_ENOFREE,   /* no coordinate is free */
    DYN_FORWARD_ENOMEM,
    DYN_FORWARD_ESINGULAR, /* M_ff is not positive definite at some state */
    DYN_FORWARD_ECALLBACK, /* a prescribe or applied callback returned non-zero */
    DYN_FORWARD_ESTEP,     /* the driver failed: step size underflow or too many steps */
    DYN_FORWARD_NSTATUS
} dyn_forward_status;

/* Explicit steppers only: the right-hand side has no Jacobian. */
typedef enum { DYN_FORWARD_RK8PD = 0, DYN_FORWARD_RKF45, DYN_FORWARD_RKCK, DYN_FORWARD_MSADAMS } dyn_forward_stepper;

typedef struct {
    int stepper;         /* dyn_forward_stepper */
    double h0;           /* first step, s (> 0) */
    double epsabs, epsrel; /* GSL's local error targets (>= 0, not both 0) */
    size_t max_steps;    /* per dyn_forward_advance call; 0 = no limit */
} dyn_forward_opts;

/* Fills the non-free entries of q, qdot, qddot (ncoord each) for time t; free entries are
 * ignored.  Return 0, or non-zero to stop the integration. */
typedef int (*dyn_forward_prescribe_fn)(void *ctx, double t, double *q, double *qdot,
                                        double *qddot);
/* Writes the applied generalized forces (ncoord, zeroed before the call) at a state. */
typedef int (*dyn_forward_applied_fn)(void *ctx, double t, const double *q,
                                      const double *qdot, double *force);

typedef struct dyn_forward dyn_forward;

/* Message for a status code; never NULL. */
const char *dyn_forward_strerror(int status);

/* Creates an integrator for a copy of *m.  free_mask[k] != 0 marks coordinate k free
 * (ncoord entries).  The state starts at t = 0 with q = qdot = 0 until dyn_forward_reset.
 * *out is set only on success; release it with dyn_forward_free. */
__attribute__((warn_unused_result))
int dyn_forward_alloc(const dyn_model *m, const unsigned char *free_mask,
                      const dyn_forward_opts *opts, dyn_forward **out);

/* Releases everything; NULL is allowed. */
void dyn_forward_free(dyn_forward *f);

/* Installs the callbacks (either may be NULL: locked coordinates, no applied forces); ctx
 * is passed through and must outlive the integrator's use of it. */
void dyn_forward_set_callbacks(dyn_forward *f, dyn_forward_prescribe_fn prescribe,
                               dyn_forward_applied_fn applied, void *ctx);

/* The integrator's own copy of the model, for changes between advance calls (a muscle's
 * constants switching by phase, a hand-held load put down); owned by f and valid until
 * dyn_forward_free; the next call validates it again.  NULL for a NULL f. */
dyn_model *dyn_forward_model(dyn_forward *f);

/* Restarts at time t from full-length q and qdot: free coordinates start there, locked
 * ones hold q with zero velocity; the driver's step history is reset. */
__attribute__((warn_unused_result))
int dyn_forward_reset(dyn_forward *f, double t, const double *q, const double *qdot);

/* Integrates from the current time to t1 (> current time, adaptive steps) and writes the
 * full state at t1 (q, qdot: ncoord each; either may be NULL).  On error the state is
 * where the driver stopped. */
__attribute__((warn_unused_result))
int dyn_forward_advance(dyn_forward *f, double t1, double *q, double *qdot);

/* The accelerations the integrator uses at a full state (time t for the callbacks):
 * free entries from the equation above, others prescribed or 0. */
__attribute__((warn_unused_result))
int dyn_forward_accel(dyn_forward *f, double t, const double *q, const double *qdot,
                      double *qddot);

/* Current time of the integrator (NaN for a NULL f). */
double dyn_forward_time(const dyn_forward *f);

#endif
