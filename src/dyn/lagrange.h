/* lagrange.h - inverse and forward-dynamics terms from Lagrange's equation (MODEL.md 4-5).
 *
 * The kinetic energy T(q, qdot) of a dyn_model's bodies and its gravitational potential
 * V(q) are written once, over the automatic-differentiation types of hyperdual.h, and
 *     Q_i = d/dt(dL/dqdot_i) - dL/dq_i,   L = T - V
 * comes out exactly from one evaluation per frame.  That Q is the rigid-body ("net")
 * generalized force: for an angle of a Cardan sequence the joint moment about that angle's
 * own axis, for a translation the force along it.
 *
 * Muscle elements (MODEL.md 5) add spring energy to V and Rayleigh dissipation
 * R = 1/2 alpha mu ldot^2; their generalized force is
 *     Q_m = -(K1 (l - E1) + K2 (l - E2) + alpha(ldot) mu ldot) dl/dq,
 * the generalized force the element applies, -(dV_m/dq + dR_m/dqdot), with the Hill factor
 * alpha taken at the current velocity (a force-velocity scaling of the dashpot, not a term
 * to differentiate).  drive = net - sum of Q_m is then Lagrange's equation with the
 * muscles' V_m and R_m included: what a joint must add to the modelled muscles.  l, ldot
 * and the moment arms dl/dq are exact (the same differentiation).
 *
 * No state is kept: every function takes the model and a state and fills plain arrays.
 * Each call validates the model with dyn_model_check. */
#ifndef PITCHLAB_DYN_LAGRANGE_H
#define PITCHLAB_DYN_LAGRANGE_H

#include <stddef.h>

#include "dyn/model.h"

typedef enum {
    DYN_LAGRANGE_OK = 0,
    DYN_LAGRANGE_EINVAL,   /* NULL pointer or non-finite state */
    DYN_LAGRANGE_EMODEL,   /* the model fails dyn_model_check */
    DYN_LAGRANGE_EGEOMETRY,/* a muscle's two ends coincide: its length has no derivative there */
    DYN_LAGRANGE_NSTATUS
} dyn_lagrange_status;

/* One frame's results; entries at and beyond ncoord / nmuscle are zero. */
typedef struct {
    size_t ncoord, nmuscle;
    double net[DYN_MODEL_MAX_COORDS];       /* rigid-body Q (N m or N) */
    double drive[DYN_MODEL_MAX_COORDS];     /* net - sum over muscles of muscle_q */
    double muscle_q[DYN_MODEL_MAX_MUSCLES][DYN_MODEL_MAX_COORDS]; /* Q_m of each element */
    double moment_arm[DYN_MODEL_MAX_MUSCLES][DYN_MODEL_MAX_COORDS]; /* dl/dq (m, or 1 for lengths);
                                       exactly 0 off dyn_model_muscle_spans */
    double length[DYN_MODEL_MAX_MUSCLES];   /* m */
    double velocity[DYN_MODEL_MAX_MUSCLES]; /* m/s, positive lengthening */
    double force[DYN_MODEL_MAX_MUSCLES];    /* tension, N */
    double kinetic;                   /* T, J */
    double gravity_energy;            /* sum of m g . x_G, J (zero at the lab origin) */
    double spring_energy;             /* sum of muscle spring energies, J */
} dyn_lagrange_result;

/* Message for a status code; never NULL. */
const char *dyn_lagrange_strerror(int status);

/* Inverse dynamics of one frame: q, qdot, qddot each hold m->ncoord values.  Fills *out
 * completely on success; on error *out is unspecified. */
__attribute__((warn_unused_result))
int dyn_lagrange_inverse(const dyn_model *m, const double *q, const double *qdot,
                         const double *qddot, dyn_lagrange_result *out);

/* The same frame for two models that differ only in the mass of their last body (the ball
 * of MODEL.md 4: no body hangs from it): out[0] is dyn_lagrange_inverse of m, out[1] that of m
 * with the last body's mass replaced by last_mass (finite, >= 0), both to the same bits, from
 * one outward pass (the bodies' frames and the muscles depend on no mass, and the last body's
 * terms are the last ones added).  Errors as dyn_lagrange_inverse's; EINVAL also for a
 * negative or non-finite last_mass. */
__attribute__((warn_unused_result))
int dyn_lagrange_inverse_pair(const dyn_model *m, double last_mass, const double *q, const double *qdot,
                              const double *qddot, dyn_lagrange_result out[2]);

/* The muscle elements alone at a state (q, qdot: m->ncoord values each): each element's
 * length, lengthening velocity and tension into length, velocity and force (m->nmuscle
 * values each), the same numbers to the bit as dyn_lagrange_inverse's `length`, `velocity`
 * and `force`, from the bodies' poses alone as values and rates (no derivatives by q, no
 * velocities or energies): a small part of its work, for synthetic EMG, which needs the
 * tensions only.  Errors as dyn_lagrange_inverse's. */
__attribute__((warn_unused_result))
int dyn_lagrange_muscles(const dyn_model *m, const double *q, const double *qdot, double *length,
                         double *velocity, double *force);

/* The mass matrix M(q) (ncoord x ncoord, row-major, symmetric), computed exactly as
 * M_ij = dT/dqdot_i at qdot = e_j. */
__attribute__((warn_unused_result))
int dyn_lagrange_mass_matrix(const dyn_model *m, const double *q, double *mass);

/* mx = M(q) x for an ncoord vector x, in one evaluation (dT/dqdot at qdot = x); the
 * forward integrator needs only some columns and one product, not all of M. */
__attribute__((warn_unused_result))
int dyn_lagrange_mass_times(const dyn_model *m, const double *q, const double *x, double *mx);

/* The bias h(q, qdot) such that the generalized force the joints supply is
 * M(q) qddot + h: velocity-product and gravity terms plus the muscles' -Q_m
 * (ncoord values). */
__attribute__((warn_unused_result))
int dyn_lagrange_bias(const dyn_model *m, const double *q, const double *qdot, double *h);

/* T and V = gravity + muscle spring energy at a state. */
__attribute__((warn_unused_result))
int dyn_lagrange_energy(const dyn_model *m, const double *q, const double *qdot,
                        double *kinetic, double *potential);

#endif
