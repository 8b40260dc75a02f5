/* newton.h - recursive Newton-Euler inverse dynamics of a dyn_model (MODEL.md 4).
 *
 * The project's independent check on lagrange.h and its "Newtonian model": the same bodies
 * and joints, computed by an outward pass of velocities and accelerations and an inward
 * pass of forces and moments, in plain doubles, sharing nothing with the Lagrangian engine
 * but the model description.  Each joint primitive's generalized force is the joint wrench
 * projected on that primitive's own axis (the joint-coordinate-system moment of a Cardan
 * angle, the force along a translation), so for rigid bodies the result equals
 * dyn_lagrange_inverse's `net` to rounding.  Muscle elements in the model are ignored here.
 * With the arm's ball body given the ball's mass (dyn_model_arm_param.ball_mass) this is the
 * Newtonian pitching model; the project's default is ball on for `newton`, off for
 * `lagrange`, a choice the caller makes when building the model. */
#ifndef PITCHLAB_DYN_NEWTON_H
#define PITCHLAB_DYN_NEWTON_H

#include <stddef.h>

#include "dyn/model.h"

typedef enum {
    DYN_NEWTON_OK = 0,
    DYN_NEWTON_EINVAL, /* NULL pointer or non-finite state */
    DYN_NEWTON_EMODEL, /* the model fails dyn_model_check */
    DYN_NEWTON_NSTATUS
} dyn_newton_status;

typedef struct {
    size_t ncoord, nbody;
    double q[DYN_MODEL_MAX_COORDS];            /* generalized forces, entries >= ncoord zero */
    double force[DYN_MODEL_MAX_BODIES][3];     /* force of the parent on each body, lab axes, N */
    double moment[DYN_MODEL_MAX_BODIES][3];    /* moment of the parent on each body about the
                                            body's origin (its joint centre), lab axes, N m */
    /* The outward pass's kinematics of each body, for the joint loads and powers of
     * src/dyn/loads.h: */
    double rot[DYN_MODEL_MAX_BODIES][3][3];    /* lab <- body axes (columns are the body's axes) */
    double origin[DYN_MODEL_MAX_BODIES][3];    /* the body's origin (joint centre) in the lab, m */
    double origin_vel[DYN_MODEL_MAX_BODIES][3];/* its velocity, m/s */
    double omega[DYN_MODEL_MAX_BODIES][3];     /* the body's angular velocity, lab axes, rad/s */
} dyn_newton_result;

/* Message for a status code; never NULL. */
const char *dyn_newton_strerror(int status);

/* Inverse dynamics of one frame (q, qdot, qddot: m->ncoord values each).  Fills *out
 * completely on success; on error *out is unspecified. */
__attribute__((warn_unused_result))
int dyn_newton_inverse(const dyn_model *m, const double *q, const double *qdot,
                       const double *qddot, dyn_newton_result *out);

/* The same frame for two models that differ only in the mass of their last body (the ball:
 * no body hangs from it): out[0] is dyn_newton_inverse of m, out[1] that of m with the last
 * body's mass replaced by last_mass (finite, >= 0), both to the same bits, from one outward
 * pass.  Errors as dyn_newton_inverse's; EINVAL also for a negative or non-finite last_mass. */
__attribute__((warn_unused_result))
int dyn_newton_inverse_pair(const dyn_model *m, double last_mass, const double *q, const double *qdot,
                            const double *qddot, dyn_newton_result out[2]);

#endif
