/* hyperdual.h - exact forward-mode derivatives for Lagrange's equation (MODEL.md 4).
 *
 * MODEL.md 4 requires the derivatives of L = T - V to be exact ("no finite differences"),
 * taken by the machine over one readable definition of the energies.  This header gives the
 * number types those energies are written in.  A quantity f(q, qdot) of a mechanism with
 * n <= DYN_HYPERDUAL_N coordinates is evaluated at
 *     q    + e2 qdot  + sum_k e1_k  u_k
 *     qdot + e2 qddot + sum_k e1'_k u_k          (e2^2 = e1_k^2 = e1_k e1_j = 0)
 * where e2 is the one shared "time" direction and e1_k, e1'_k are per-coordinate first-order
 * directions.  One evaluation then yields, all exactly:
 *     v     = f
 *     t     = df/dt along the motion          (the e2 part)
 *     q[k]  = df/dq_k                         (the e1_k part)
 *     d[k]  = df/dqdot_k                      (the e1'_k part)
 *     dt[k] = d/dt (df/dqdot_k)               (the e1'_k e2 part)
 * so for f = L the Euler-Lagrange terms d/dt(dL/dqdot_k) - dL/dq_k come out of a single
 * pass.  The mixed e1_k e2 parts are not carried: no term of Lagrange's equation needs them
 * and a product's e1 e2 part only ever involves the same direction, so dropping them is exact.
 *
 * Two types keep the work down.  Positions and rotations depend on q alone, so their qdot
 * parts are identically zero: dyn_hyperdual_q carries only v, t and q[].  Velocities and energies are
 * dyn_hyperdual_x, with everything.  Mixed products (dyn_hyperdual_q times dyn_hyperdual_x) skip the known zeros.
 *
 * Everything is static inline over fixed-size arrays so the compiler unrolls and vectorises
 * the DYN_HYPERDUAL_N loops.  Results are written through pointers; every operation reads all of its
 * inputs' scalar parts first and then fills each array slot from the same slot of its
 * inputs, so the result may alias any operand.  Coordinates beyond the mechanism's n carry
 * zeros and cost a few wasted lanes, which is cheaper than a run-time length. */
#ifndef PITCHLAB_DYN_HYPERDUAL_H
#define PITCHLAB_DYN_HYPERDUAL_H

#include <math.h>
#include <stddef.h>

/* Largest number of generalized coordinates a mechanism may have: the arm's 13 and one
 * spare, an even count so the loops fill whole SSE2 registers. */
#define DYN_HYPERDUAL_N 14

/* A function of the coordinates q only (its qdot derivatives are zero by construction). */
typedef struct {
    double v;       /* value */
    double t;       /* time derivative along (qdot, qddot) */
    double q[DYN_HYPERDUAL_N]; /* partial derivatives with respect to q_k */
} dyn_hyperdual_q;

/* A function of q and qdot. */
typedef struct {
    double v;
    double t;
    double q[DYN_HYPERDUAL_N];  /* d/dq_k */
    double d[DYN_HYPERDUAL_N];  /* d/dqdot_k */
    double dt[DYN_HYPERDUAL_N]; /* d/dt of d/dqdot_k */
} dyn_hyperdual_x;

/* ---- dyn_hyperdual_q ---------------------------------------------------------------------------- */

/* r = the constant c. */
static inline void dyn_hyperdual_q_const(dyn_hyperdual_q *r, double c)
{
    r->v = c;
    r->t = 0.0;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = 0.0;
}

/* r = coordinate k itself, at value q moving at rate qdot.  k must be < DYN_HYPERDUAL_N. */
static inline void dyn_hyperdual_q_coord(dyn_hyperdual_q *r, size_t k, double q, double qdot)
{
    dyn_hyperdual_q_const(r, q);
    r->t = qdot;
    r->q[k] = 1.0;
}

static inline void dyn_hyperdual_q_add(dyn_hyperdual_q *r, const dyn_hyperdual_q *a, const dyn_hyperdual_q *b)
{
    r->v = a->v + b->v;
    r->t = a->t + b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = a->q[k] + b->q[k];
}

static inline void dyn_hyperdual_q_sub(dyn_hyperdual_q *r, const dyn_hyperdual_q *a, const dyn_hyperdual_q *b)
{
    r->v = a->v - b->v;
    r->t = a->t - b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = a->q[k] - b->q[k];
}

/* r = s a for a plain number s. */
static inline void dyn_hyperdual_q_scale(dyn_hyperdual_q *r, double s, const dyn_hyperdual_q *a)
{
    r->v = s * a->v;
    r->t = s * a->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = s * a->q[k];
}

/* r = a + s b (the inner step of every dot product and rotation). */
static inline void dyn_hyperdual_q_axpy(dyn_hyperdual_q *r, const dyn_hyperdual_q *a, double s, const dyn_hyperdual_q *b)
{
    r->v = a->v + s * b->v;
    r->t = a->t + s * b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = a->q[k] + s * b->q[k];
}

static inline void dyn_hyperdual_q_mul(dyn_hyperdual_q *r, const dyn_hyperdual_q *a, const dyn_hyperdual_q *b)
{
    const double av = a->v, bv = b->v;
    r->t = av * b->t + a->t * bv;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = av * b->q[k] + a->q[k] * bv;
    r->v = av * bv;
}

/* r = a b + c d, the two-term sum a rotation needs, in one pass. */
static inline void dyn_hyperdual_q_mul2(dyn_hyperdual_q *r, const dyn_hyperdual_q *a, const dyn_hyperdual_q *b, const dyn_hyperdual_q *c,
                             const dyn_hyperdual_q *d)
{
    const double av = a->v, bv = b->v, cv = c->v, dv = d->v;
    r->t = av * b->t + a->t * bv + cv * d->t + c->t * dv;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++)
        r->q[k] = av * b->q[k] + a->q[k] * bv + cv * d->q[k] + c->q[k] * dv;
    r->v = av * bv + cv * dv;
}

/* The pair (x, y) turned by the angle whose cosine and sine are c, s:
 * x' = c x + s y, y' = -s x + c y, in place.  x and y must be distinct objects (restrict):
 * one loop over both keeps it vectorisable, which the aliasing-tolerant mul2 is not. */
static inline void dyn_hyperdual_q_rotate(dyn_hyperdual_q *restrict x, dyn_hyperdual_q *restrict y, const dyn_hyperdual_q *restrict c,
                               const dyn_hyperdual_q *restrict s)
{
    const double xv = x->v, yv = y->v, cv = c->v, sv = s->v;
    const double xt = x->t, yt = y->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        const double xq = x->q[k], yq = y->q[k];
        x->q[k] = cv * xq + c->q[k] * xv + sv * yq + s->q[k] * yv;
        y->q[k] = -sv * xq - s->q[k] * xv + cv * yq + c->q[k] * yv;
    }
    x->t = cv * xt + c->t * xv + sv * yt + s->t * yv;
    y->t = -sv * xt - s->t * xv + cv * yt + c->t * yv;
    x->v = cv * xv + sv * yv;
    y->v = -sv * xv + cv * yv;
}

/* sin and cos of a together (chain rule with the exact derivative cos, -sin). */
static inline void dyn_hyperdual_q_sincos(dyn_hyperdual_q *s, dyn_hyperdual_q *c, const dyn_hyperdual_q *a)
{
    const double sv = sin(a->v), cv = cos(a->v), at = a->t;
    double aq[DYN_HYPERDUAL_N];
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) aq[k] = a->q[k];
    s->v = sv;
    c->v = cv;
    s->t = cv * at;
    c->t = -sv * at;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        s->q[k] = cv * aq[k];
        c->q[k] = -sv * aq[k];
    }
}

/* r = sqrt(a).  a->v must be > 0: the derivative of sqrt does not exist at 0. */
static inline void dyn_hyperdual_q_sqrt(dyn_hyperdual_q *r, const dyn_hyperdual_q *a)
{
    const double sv = sqrt(a->v), g = 0.5 / sv;
    r->v = sv;
    r->t = g * a->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) r->q[k] = g * a->q[k];
}

/* ---- dyn_hyperdual_x ---------------------------------------------------------------------------- */

static inline void dyn_hyperdual_x_const(dyn_hyperdual_x *r, double c)
{
    r->v = c;
    r->t = 0.0;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        r->q[k] = 0.0;
        r->d[k] = 0.0;
        r->dt[k] = 0.0;
    }
}

/* r = qdot_k itself, at value qdot moving at rate qddot.  k must be < DYN_HYPERDUAL_N. */
static inline void dyn_hyperdual_x_rate(dyn_hyperdual_x *r, size_t k, double qdot, double qddot)
{
    dyn_hyperdual_x_const(r, qdot);
    r->t = qddot;
    r->d[k] = 1.0;
}

/* Widen a function of q to the full type (its qdot parts are zero). */
static inline void dyn_hyperdual_x_from_q(dyn_hyperdual_x *r, const dyn_hyperdual_q *a)
{
    r->v = a->v;
    r->t = a->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        r->q[k] = a->q[k];
        r->d[k] = 0.0;
        r->dt[k] = 0.0;
    }
}

static inline void dyn_hyperdual_x_add(dyn_hyperdual_x *r, const dyn_hyperdual_x *a, const dyn_hyperdual_x *b)
{
    r->v = a->v + b->v;
    r->t = a->t + b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        r->q[k] = a->q[k] + b->q[k];
        r->d[k] = a->d[k] + b->d[k];
        r->dt[k] = a->dt[k] + b->dt[k];
    }
}

/* r = a + s b for a plain number s. */
static inline void dyn_hyperdual_x_axpy(dyn_hyperdual_x *r, const dyn_hyperdual_x *a, double s, const dyn_hyperdual_x *b)
{
    r->v = a->v + s * b->v;
    r->t = a->t + s * b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        r->q[k] = a->q[k] + s * b->q[k];
        r->d[k] = a->d[k] + s * b->d[k];
        r->dt[k] = a->dt[k] + s * b->dt[k];
    }
}

/* r = a + b for a function b of q only. */
static inline void dyn_hyperdual_x_add_q(dyn_hyperdual_x *r, const dyn_hyperdual_x *a, const dyn_hyperdual_q *b)
{
    r->v = a->v + b->v;
    r->t = a->t + b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        r->q[k] = a->q[k] + b->q[k];
        r->d[k] = a->d[k];
        r->dt[k] = a->dt[k];
    }
}

static inline void dyn_hyperdual_x_scale(dyn_hyperdual_x *r, double s, const dyn_hyperdual_x *a)
{
    r->v = s * a->v;
    r->t = s * a->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        r->q[k] = s * a->q[k];
        r->d[k] = s * a->d[k];
        r->dt[k] = s * a->dt[k];
    }
}

/* r = r + s a^2: the kinetic-energy terms, without a temporary. */
static inline void dyn_hyperdual_x_add_sq(dyn_hyperdual_x *r, double s, const dyn_hyperdual_x *a)
{
    const double av = a->v, at = a->t, s2 = 2.0 * s;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        const double ad = a->d[k];
        r->dt[k] += s2 * (av * a->dt[k] + ad * at);
        r->d[k] += s2 * av * ad;
        r->q[k] += s2 * av * a->q[k];
    }
    r->t += s2 * av * at;
    r->v += s * av * av;
}

/* r = r + s u for the generalized velocity u = qdot_k moving at rate qddot_k: how a joint
 * primitive adds its own rate without building a full number. */
static inline void dyn_hyperdual_x_add_rate(dyn_hyperdual_x *r, size_t k, double s, double qdot, double qddot)
{
    r->v += s * qdot;
    r->t += s * qddot;
    r->d[k] += s;
}

/* r = a b, both full. */
static inline void dyn_hyperdual_x_mul(dyn_hyperdual_x *r, const dyn_hyperdual_x *a, const dyn_hyperdual_x *b)
{
    const double av = a->v, bv = b->v, at = a->t, bt = b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        const double ad = a->d[k], bd = b->d[k];
        r->dt[k] = av * b->dt[k] + ad * bt + at * bd + a->dt[k] * bv;
        r->d[k] = av * bd + ad * bv;
        r->q[k] = av * b->q[k] + a->q[k] * bv;
    }
    r->t = av * bt + at * bv;
    r->v = av * bv;
}

/* r = a b for a function a of q only (its d and dt parts are zero, so they are skipped). */
static inline void dyn_hyperdual_x_mul_q(dyn_hyperdual_x *r, const dyn_hyperdual_q *a, const dyn_hyperdual_x *b)
{
    const double av = a->v, bv = b->v, at = a->t, bt = b->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        const double bd = b->d[k];
        r->dt[k] = av * b->dt[k] + at * bd;
        r->d[k] = av * bd;
        r->q[k] = av * b->q[k] + a->q[k] * bv;
    }
    r->t = av * bt + at * bv;
    r->v = av * bv;
}

/* The full-type twin of dyn_hyperdual_q_rotate: x' = c x + s y, y' = -s x + c y for functions c, s of
 * q only; x and y distinct. */
static inline void dyn_hyperdual_x_rotate(dyn_hyperdual_x *restrict x, dyn_hyperdual_x *restrict y, const dyn_hyperdual_q *restrict c,
                               const dyn_hyperdual_q *restrict s)
{
    const double xv = x->v, yv = y->v, cv = c->v, sv = s->v;
    const double xt = x->t, yt = y->t, ct = c->t, st = s->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        const double xq = x->q[k], yq = y->q[k], xd = x->d[k], yd = y->d[k];
        const double xdt = x->dt[k], ydt = y->dt[k], cq = c->q[k], sq = s->q[k];
        x->q[k] = cv * xq + cq * xv + sv * yq + sq * yv;
        y->q[k] = -sv * xq - sq * xv + cv * yq + cq * yv;
        x->d[k] = cv * xd + sv * yd;
        y->d[k] = -sv * xd + cv * yd;
        x->dt[k] = cv * xdt + ct * xd + sv * ydt + st * yd;
        y->dt[k] = -sv * xdt - st * xd + cv * ydt + ct * yd;
    }
    x->t = cv * xt + ct * xv + sv * yt + st * yv;
    y->t = -sv * xt - st * xv + cv * yt + ct * yv;
    x->v = cv * xv + sv * yv;
    y->v = -sv * xv + cv * yv;
}

/* r = a b + c d for functions a, c of q only: one component of an elementary rotation. */
static inline void dyn_hyperdual_x_mul2_q(dyn_hyperdual_x *r, const dyn_hyperdual_q *a, const dyn_hyperdual_x *b, const dyn_hyperdual_q *c,
                               const dyn_hyperdual_x *d)
{
    const double av = a->v, bv = b->v, at = a->t, bt = b->t;
    const double cv = c->v, dv = d->v, ct = c->t, dtt = d->t;
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        const double bd = b->d[k], dd = d->d[k];
        r->dt[k] = av * b->dt[k] + at * bd + cv * d->dt[k] + ct * dd;
        r->d[k] = av * bd + cv * dd;
        r->q[k] = av * b->q[k] + a->q[k] * bv + cv * d->q[k] + c->q[k] * dv;
    }
    r->t = av * bt + at * bv + cv * dtt + ct * dv;
    r->v = av * bv + cv * dv;
}

#endif
