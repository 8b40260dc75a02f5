/* lagrange.c - Lagrange's equation over automatic differentiation (MODEL.md 4-5).
 *
 * The energies are written once, in body_energies(): an outward pass carries each body's
 * rotation and origin (functions of q: dyn_hyperdual_q) and its angular and origin velocity in its own
 * axes (functions of q and qdot: dyn_hyperdual_x) through the joint primitives, and each body adds
 * 1/2 m vG.vG + 1/2 w'Iw to T and m g . x_G to V.  Every derivative Lagrange's equation
 * needs is then read off T and V (hyperdual.h explains the parts).  Muscle lengths are
 * differentiated the same way from the bodies' positions.  See lagrange.h. */
#include "dyn/lagrange.h"

#include <math.h>
#include <string.h>

static const char *const lag_messages[DYN_LAGRANGE_NSTATUS] = {
    [DYN_LAGRANGE_OK] = "success",
    [DYN_LAGRANGE_EINVAL] = "lagrange: NULL pointer or non-finite state",
    [DYN_LAGRANGE_EMODEL] = "lagrange: invalid model",
    [DYN_LAGRANGE_EGEOMETRY] = "lagrange: a muscle's origin and insertion coincide",
};

const char *dyn_lagrange_strerror(int status)
{
    if (status < 0 || status >= DYN_LAGRANGE_NSTATUS) return "lagrange: unknown status";
    return lag_messages[status];
}

/* A body frame as the outward pass knows it. */
typedef struct {
    dyn_hyperdual_q R[3][3]; /* lab <- body rotation: column c is the body's axis c in lab axes */
    dyn_hyperdual_q p[3];    /* origin in the lab */
    dyn_hyperdual_x w[3];    /* angular velocity in body axes */
    dyn_hyperdual_x v[3];    /* velocity of the origin in body axes */
} lag_frame;

/* The axes following `a` in cyclic order: a rotation about a mixes these two. */
static const int next1[3] = {1, 2, 0}, next2[3] = {2, 0, 1};

static void ground_frame(lag_frame *f)
{
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) dyn_hyperdual_q_const(&f->R[r][c], r == c ? 1.0 : 0.0);
        dyn_hyperdual_q_const(&f->p[r], 0.0);
        dyn_hyperdual_x_const(&f->w[r], 0.0);
        dyn_hyperdual_x_const(&f->v[r], 0.0);
    }
}

/* Moves frame f to a body's joint origin at offset r (in f's axes): the origin's velocity
 * gains w x r.  A moving offset (rate rd, acceleration rdd, explicit functions of time)
 * also adds rd itself, and r carries rd as its time derivative. */
static void shift(lag_frame *f, const dyn_model_body *body)
{
    const double *r = body->offset, *rd = body->offset_rate, *rdd = body->offset_accel;
    int moving = 0;
    for (int a = 0; a < 3; a++) moving |= rd[a] != 0.0 || rdd[a] != 0.0;
    if (!moving) {
        for (int a = 0; a < 3; a++) {
            const int i = next1[a], j = next2[a];
            dyn_hyperdual_x_axpy(&f->v[a], &f->v[a], r[j], &f->w[i]);
            dyn_hyperdual_x_axpy(&f->v[a], &f->v[a], -r[i], &f->w[j]);
            for (int b = 0; b < 3; b++) dyn_hyperdual_q_axpy(&f->p[a], &f->p[a], r[b], &f->R[a][b]);
        }
        return;
    }
    dyn_hyperdual_q rq[3];
    for (int a = 0; a < 3; a++) {
        dyn_hyperdual_q_const(&rq[a], r[a]);
        rq[a].t = rd[a];
    }
    dyn_hyperdual_x t;
    dyn_hyperdual_q u;
    for (int a = 0; a < 3; a++) {
        const int i = next1[a], j = next2[a];
        dyn_hyperdual_x_mul_q(&t, &rq[j], &f->w[i]);
        dyn_hyperdual_x_add(&f->v[a], &f->v[a], &t);
        dyn_hyperdual_x_mul_q(&t, &rq[i], &f->w[j]);
        dyn_hyperdual_x_axpy(&f->v[a], &f->v[a], -1.0, &t);
        f->v[a].v += rd[a];
        f->v[a].t += rdd[a];
        for (int b = 0; b < 3; b++) {
            dyn_hyperdual_q_mul(&u, &f->R[a][b], &rq[b]);
            dyn_hyperdual_q_add(&f->p[a], &f->p[a], &u);
        }
    }
}

/* Applies one joint primitive: rotation about, or translation along, f's axis a by
 * sign * q[c] at rate sign * qdot[c]. */
static void move(lag_frame *f, const dyn_model_prim *pr, const double *q, const double *qdot,
                 const double *qddot)
{
    const int a = pr->axis, i = next1[a], j = next2[a];
    const size_t c = pr->coord;
    const double s = pr->sign;
    dyn_hyperdual_q amount;
    dyn_hyperdual_q_coord(&amount, c, s * q[c], s * qdot[c]);
    amount.q[c] = s;
    if (pr->kind == DYN_MODEL_PRIM_ROT) {
        dyn_hyperdual_q sn, cs;
        dyn_hyperdual_q_sincos(&sn, &cs, &amount);
        /* The new axes i', j' are cos e_i + sin e_j and -sin e_i + cos e_j; a vector's
         * components in the new axes follow the same formula. */
        for (int r = 0; r < 3; r++) dyn_hyperdual_q_rotate(&f->R[r][i], &f->R[r][j], &cs, &sn);
        dyn_hyperdual_x_rotate(&f->w[i], &f->w[j], &cs, &sn);
        dyn_hyperdual_x_rotate(&f->v[i], &f->v[j], &cs, &sn);
        dyn_hyperdual_x_add_rate(&f->w[a], c, s, qdot[c], qddot[c]);
    } else {
        /* The origin slides along axis a of a frame turning at w: v += w x (d e_a) + ddot e_a. */
        dyn_hyperdual_x t;
        dyn_hyperdual_x_mul_q(&t, &amount, &f->w[j]);
        dyn_hyperdual_x_add(&f->v[i], &f->v[i], &t);
        dyn_hyperdual_x_mul_q(&t, &amount, &f->w[i]);
        dyn_hyperdual_x_axpy(&f->v[j], &f->v[j], -1.0, &t);
        dyn_hyperdual_x_add_rate(&f->v[a], c, s, qdot[c], qddot[c]);
        dyn_hyperdual_q t2;
        for (int r = 0; r < 3; r++) {
            dyn_hyperdual_q_mul(&t2, &f->R[r][a], &amount);
            dyn_hyperdual_q_add(&f->p[r], &f->p[r], &t2);
        }
    }
}

/* Body b's frame from its parent's (or the ground's): its offset, then its primitives. */
static void body_frame(const dyn_model *m, size_t b, const double *q, const double *qdot, const double *qddot,
                       lag_frame *frame)
{
    const dyn_model_body *body = &m->body[b];
    lag_frame *f = &frame[b];
    if (body->parent == DYN_MODEL_GROUND)
        ground_frame(f);
    else
        *f = frame[body->parent];
    shift(f, body);
    for (size_t k = 0; k < body->nprim; k++) move(f, &body->prim[k], q, qdot, qddot);
}

/* Adds a body of mass `mass` (its com and inertia from *body) in frame f to T and V. */
static void body_energy(const dyn_model *m, const dyn_model_body *body, double mass, const lag_frame *f,
                        dyn_hyperdual_x *T, dyn_hyperdual_q *V)
{
    /* T += 1/2 m vG.vG + 1/2 sum I_k w_k^2, with vG = v + w x com.  Zero masses and
     * inertias (point masses, massless frames) contribute exactly nothing: skip them. */
    for (int a = 0; a < 3; a++) {
        const int i = next1[a], j = next2[a];
        if (mass != 0.0) {
            dyn_hyperdual_x vg;
            dyn_hyperdual_x_axpy(&vg, &f->v[a], body->com[j], &f->w[i]);
            dyn_hyperdual_x_axpy(&vg, &vg, -body->com[i], &f->w[j]);
            dyn_hyperdual_x_add_sq(T, 0.5 * mass, &vg);
        }
        if (body->inertia[a] != 0.0) dyn_hyperdual_x_add_sq(T, 0.5 * body->inertia[a], &f->w[a]);
    }
    /* V -= m g . x_G (gravity points down, so the potential grows upward). */
    for (int r = 0; r < 3; r++) {
        if (m->gravity[r] == 0.0) continue;
        dyn_hyperdual_q_axpy(V, V, -mass * m->gravity[r], &f->p[r]);
        for (int c = 0; c < 3; c++)
            dyn_hyperdual_q_axpy(V, V, -mass * m->gravity[r] * body->com[c], &f->R[r][c]);
    }
}

/* The model's energies: the outward pass over bodies [0, nbody), filling frame[] (one per
 * body), T (kinetic) and V (gravity only; muscle springs are added by the callers from
 * lengths), each body's terms added in body order. */
static void body_energies(const dyn_model *m, size_t nbody, const double *q, const double *qdot,
                          const double *qddot, lag_frame *frame, dyn_hyperdual_x *T, dyn_hyperdual_q *V)
{
    dyn_hyperdual_x_const(T, 0.0);
    dyn_hyperdual_q_const(V, 0.0);
    for (size_t b = 0; b < nbody; b++) {
        body_frame(m, b, q, qdot, qddot, frame);
        body_energy(m, &m->body[b], m->body[b].mass, &frame[b], T, V);
    }
}

/* Length of muscle mu from the frames (value, rate ldot, and dl/dq in len->q). */
static int muscle_length(const dyn_model_muscle *mu, const lag_frame *frame, dyn_hyperdual_q *len)
{
    dyn_hyperdual_q end[2][3];
    const int body[2] = {mu->origin_body, mu->insertion_body};
    const double *pt[2] = {mu->origin, mu->insertion};
    for (int e = 0; e < 2; e++) {
        for (int r = 0; r < 3; r++) {
            if (body[e] == DYN_MODEL_GROUND) {
                dyn_hyperdual_q_const(&end[e][r], pt[e][r]);
                continue;
            }
            const lag_frame *f = &frame[body[e]];
            end[e][r] = f->p[r];
            for (int c = 0; c < 3; c++) dyn_hyperdual_q_axpy(&end[e][r], &end[e][r], pt[e][c], &f->R[r][c]);
        }
    }
    dyn_hyperdual_q sum, d, sq;
    dyn_hyperdual_q_const(&sum, 0.0);
    for (int r = 0; r < 3; r++) {
        dyn_hyperdual_q_sub(&d, &end[1][r], &end[0][r]);
        dyn_hyperdual_q_mul(&sq, &d, &d);
        dyn_hyperdual_q_add(&sum, &sum, &sq);
    }
    if (!(sum.v > 0.0)) return DYN_LAGRANGE_EGEOMETRY;
    dyn_hyperdual_q_sqrt(len, &sum);
    return DYN_LAGRANGE_OK;
}

/* ---- the poses alone, for the muscles-only pass ----------------------------------------
 * A value and its time derivative: the v and t parts of a dyn_hyperdual_q, which its
 * operations compute from the v and t parts alone.  The helpers below repeat those
 * operations' v and t lines (hyperdual.h) expression for expression, so the poses, lengths
 * and velocities come out to the same bits as body_energies' and muscle_length's. */
typedef struct {
    double v, t;
} lag_dual;

typedef struct {
    lag_dual R[3][3], p[3];
} lag_pose;

static void dual_axpy(lag_dual *r, const lag_dual *a, double s, const lag_dual *b)
{
    r->v = a->v + s * b->v;
    r->t = a->t + s * b->t;
}

/* r += a b */
static void dual_add_mul(lag_dual *r, const lag_dual *a, const lag_dual *b)
{
    const double av = a->v, bv = b->v;
    const double t = av * b->t + a->t * bv, v = av * bv;
    r->v = r->v + v;
    r->t = r->t + t;
}

static void dual_rotate(lag_dual *x, lag_dual *y, const lag_dual *c, const lag_dual *s)
{
    const double xv = x->v, yv = y->v, cv = c->v, sv = s->v;
    const double xt = x->t, yt = y->t;
    x->t = cv * xt + c->t * xv + sv * yt + s->t * yv;
    y->t = -sv * xt - s->t * xv + cv * yt + c->t * yv;
    x->v = cv * xv + sv * yv;
    y->v = -sv * xv + cv * yv;
}

/* The outward pass of body_energies (ground_frame, shift, move) for R and p alone. */
static void body_poses(const dyn_model *m, const double *q, const double *qdot, lag_pose *pose)
{
    for (size_t b = 0; b < m->nbody; b++) {
        const dyn_model_body *body = &m->body[b];
        lag_pose *f = &pose[b];
        if (body->parent == DYN_MODEL_GROUND) {
            for (int r = 0; r < 3; r++) {
                for (int c = 0; c < 3; c++) f->R[r][c] = (lag_dual){r == c ? 1.0 : 0.0, 0.0};
                f->p[r] = (lag_dual){0.0, 0.0};
            }
        } else {
            *f = pose[body->parent];
        }
        const double *r = body->offset, *rd = body->offset_rate, *rdd = body->offset_accel;
        int moving = 0;
        for (int a = 0; a < 3; a++) moving |= rd[a] != 0.0 || rdd[a] != 0.0;
        for (int a = 0; a < 3; a++) {
            if (!moving) {
                for (int c = 0; c < 3; c++) dual_axpy(&f->p[a], &f->p[a], r[c], &f->R[a][c]);
            } else {
                for (int c = 0; c < 3; c++) {
                    const lag_dual rq = {r[c], rd[c]};
                    dual_add_mul(&f->p[a], &f->R[a][c], &rq);
                }
            }
        }
        for (size_t k = 0; k < body->nprim; k++) {
            const dyn_model_prim *pr = &body->prim[k];
            const int a = pr->axis, i = next1[a], j = next2[a];
            const size_t c = pr->coord;
            const lag_dual amount = {pr->sign * q[c], pr->sign * qdot[c]};
            if (pr->kind == DYN_MODEL_PRIM_ROT) {
                const double sv = sin(amount.v), cv = cos(amount.v);
                const lag_dual sn = {sv, cv * amount.t}, cs = {cv, -sv * amount.t};
                for (int row = 0; row < 3; row++) dual_rotate(&f->R[row][i], &f->R[row][j], &cs, &sn);
            } else {
                for (int row = 0; row < 3; row++) dual_add_mul(&f->p[row], &f->R[row][a], &amount);
            }
        }
    }
}

/* muscle_length's value and rate from the poses. */
static int muscle_length_rate(const dyn_model_muscle *mu, const lag_pose *pose, double *len, double *rate)
{
    lag_dual end[2][3];
    const int body[2] = {mu->origin_body, mu->insertion_body};
    const double *pt[2] = {mu->origin, mu->insertion};
    for (int e = 0; e < 2; e++) {
        for (int r = 0; r < 3; r++) {
            if (body[e] == DYN_MODEL_GROUND) {
                end[e][r] = (lag_dual){pt[e][r], 0.0};
                continue;
            }
            const lag_pose *f = &pose[body[e]];
            end[e][r] = f->p[r];
            for (int c = 0; c < 3; c++) dual_axpy(&end[e][r], &end[e][r], pt[e][c], &f->R[r][c]);
        }
    }
    lag_dual sum = {0.0, 0.0};
    for (int r = 0; r < 3; r++) {
        const lag_dual d = {end[1][r].v - end[0][r].v, end[1][r].t - end[0][r].t};
        dual_add_mul(&sum, &d, &d);
    }
    if (!(sum.v > 0.0)) return DYN_LAGRANGE_EGEOMETRY;
    const double sv = sqrt(sum.v), g = 0.5 / sv;
    *len = sv;
    *rate = g * sum.t;
    return DYN_LAGRANGE_OK;
}

static int finite_n(const double *x, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (!isfinite(x[k])) return 0;
    return 1;
}

/* The checks every entry point with a full state makes. */
static int check_state(const dyn_model *m, const double *q, const double *qdot, const double *qddot)
{
    if (!m || !q || !qdot || !qddot) return DYN_LAGRANGE_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return DYN_LAGRANGE_EMODEL;
    const size_t n = m->ncoord;
    if (!finite_n(q, n) || !finite_n(qdot, n) || !finite_n(qddot, n)) return DYN_LAGRANGE_EINVAL;
    return DYN_LAGRANGE_OK;
}

/* out's energies and Q from T and V; drive starts as Q (fill_muscles takes the muscles off). */
static void fill_net(const dyn_model *m, const dyn_hyperdual_x *T, const dyn_hyperdual_q *V, dyn_lagrange_result *out)
{
    const size_t n = m->ncoord;
    memset(out, 0, sizeof *out);
    out->ncoord = n;
    out->nmuscle = m->nmuscle;
    out->kinetic = T->v;
    out->gravity_energy = V->v;
    for (size_t k = 0; k < n; k++) out->net[k] = T->dt[k] - T->q[k] + V->q[k];
    memcpy(out->drive, out->net, sizeof out->drive);
}

/* The muscle elements of out from the bodies' frames, and drive = net - their Q. */
static int fill_muscles(const dyn_model *m, const lag_frame *frame, dyn_lagrange_result *out)
{
    const size_t n = m->ncoord;
    for (size_t i = 0; i < m->nmuscle; i++) {
        const dyn_model_muscle *mu = &m->muscle[i];
        dyn_hyperdual_q len;
        int rc = muscle_length(mu, frame, &len);
        if (rc) return rc;
        out->length[i] = len.v;
        out->velocity[i] = len.t;
        out->force[i] = dyn_muscle_tension(&mu->law, len.v, len.t, NULL, NULL);
        out->spring_energy += dyn_muscle_energy(&mu->law, len.v);
        /* Coordinates off the path between the two bodies move both ends alike; their
         * derivative is zero exactly, not the rounding residue the sum leaves. */
        unsigned char spans[DYN_MODEL_MAX_COORDS];
        if (dyn_model_muscle_spans(m, i, spans) != DYN_MODEL_OK) return DYN_LAGRANGE_EMODEL;
        for (size_t k = 0; k < n; k++) {
            out->moment_arm[i][k] = spans[k] ? len.q[k] : 0.0;
            out->muscle_q[i][k] = -out->force[i] * out->moment_arm[i][k];
            out->drive[k] -= out->muscle_q[i][k];
        }
    }
    return DYN_LAGRANGE_OK;
}

/* The muscle terms of `from` (the same frames: the muscles do not depend on any mass) into
 * out, and out's drive taken off its own net in fill_muscles' order. */
static void copy_muscles(const dyn_model *m, const dyn_lagrange_result *from, dyn_lagrange_result *out)
{
    memcpy(out->length, from->length, sizeof out->length);
    memcpy(out->velocity, from->velocity, sizeof out->velocity);
    memcpy(out->force, from->force, sizeof out->force);
    memcpy(out->moment_arm, from->moment_arm, sizeof out->moment_arm);
    memcpy(out->muscle_q, from->muscle_q, sizeof out->muscle_q);
    out->spring_energy = from->spring_energy;
    for (size_t i = 0; i < m->nmuscle; i++)
        for (size_t k = 0; k < m->ncoord; k++) out->drive[k] -= out->muscle_q[i][k];
}

/* Everything the public entry points share: checks, the energies, Q and the muscles. */
static int evaluate(const dyn_model *m, const double *q, const double *qdot,
                    const double *qddot, dyn_lagrange_result *out)
{
    int rc = check_state(m, q, qdot, qddot);
    if (rc) return rc;
    if (!out) return DYN_LAGRANGE_EINVAL;
    lag_frame frame[DYN_MODEL_MAX_BODIES];
    dyn_hyperdual_x T;
    dyn_hyperdual_q V;
    body_energies(m, m->nbody, q, qdot, qddot, frame, &T, &V);
    fill_net(m, &T, &V, out);
    return fill_muscles(m, frame, out);
}

int dyn_lagrange_inverse(const dyn_model *m, const double *q, const double *qdot,
                         const double *qddot, dyn_lagrange_result *out)
{
    return evaluate(m, q, qdot, qddot, out);
}

int dyn_lagrange_inverse_pair(const dyn_model *m, double last_mass, const double *q, const double *qdot,
                              const double *qddot, dyn_lagrange_result out[2])
{
    int rc = check_state(m, q, qdot, qddot);
    if (rc) return rc;
    if (!out || !(isfinite(last_mass) && last_mass >= 0.0)) return DYN_LAGRANGE_EINVAL;
    if (m->nbody == 0) return DYN_LAGRANGE_EMODEL;
    /* The last body has no children (a parent comes before its child), so the bodies before
     * it, every frame and the muscles are the same in both models; only its own terms, added
     * last, differ. */
    const size_t last = m->nbody - 1;
    lag_frame frame[DYN_MODEL_MAX_BODIES];
    dyn_hyperdual_x T[2];
    dyn_hyperdual_q V[2];
    body_energies(m, last, q, qdot, qddot, frame, &T[0], &V[0]);
    T[1] = T[0];
    V[1] = V[0];
    body_frame(m, last, q, qdot, qddot, frame);
    const double mass[2] = {m->body[last].mass, last_mass};
    for (int k = 0; k < 2; k++) {
        body_energy(m, &m->body[last], mass[k], &frame[last], &T[k], &V[k]);
        fill_net(m, &T[k], &V[k], &out[k]);
    }
    if ((rc = fill_muscles(m, frame, &out[0]))) return rc;
    copy_muscles(m, &out[0], &out[1]);
    return DYN_LAGRANGE_OK;
}

int dyn_lagrange_muscles(const dyn_model *m, const double *q, const double *qdot, double *length,
                         double *velocity, double *force)
{
    if (!m || !q || !qdot || !length || !velocity || !force) return DYN_LAGRANGE_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return DYN_LAGRANGE_EMODEL;
    const size_t n = m->ncoord;
    if (!finite_n(q, n) || !finite_n(qdot, n)) return DYN_LAGRANGE_EINVAL;
    lag_pose pose[DYN_MODEL_MAX_BODIES];
    body_poses(m, q, qdot, pose);
    for (size_t i = 0; i < m->nmuscle; i++) {
        int rc = muscle_length_rate(&m->muscle[i], pose, &length[i], &velocity[i]);
        if (rc) return rc;
        force[i] = dyn_muscle_tension(&m->muscle[i].law, length[i], velocity[i], NULL, NULL);
    }
    return DYN_LAGRANGE_OK;
}

int dyn_lagrange_mass_matrix(const dyn_model *m, const double *q, double *mass)
{
    if (!m || !q || !mass) return DYN_LAGRANGE_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return DYN_LAGRANGE_EMODEL;
    const size_t n = m->ncoord;
    if (!finite_n(q, n)) return DYN_LAGRANGE_EINVAL;
    double unit[DYN_MODEL_MAX_COORDS] = {0}, zero[DYN_MODEL_MAX_COORDS] = {0};
    lag_frame frame[DYN_MODEL_MAX_BODIES];
    dyn_hyperdual_x T;
    dyn_hyperdual_q V;
    for (size_t j = 0; j < n; j++) {
        unit[j] = 1.0;
        /* T = 1/2 qdot' M qdot, so dT/dqdot = M qdot = column j of M. */
        body_energies(m, m->nbody, q, unit, zero, frame, &T, &V);
        for (size_t i = 0; i < n; i++) mass[i * n + j] = T.d[i];
        unit[j] = 0.0;
    }
    /* The columns are exact to rounding; averaging makes M symmetric to the last bit, which
     * the Cholesky factorisation of the forward integrator relies on. */
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            const double s = 0.5 * (mass[i * n + j] + mass[j * n + i]);
            mass[i * n + j] = mass[j * n + i] = s;
        }
    return DYN_LAGRANGE_OK;
}

int dyn_lagrange_mass_times(const dyn_model *m, const double *q, const double *x, double *mx)
{
    if (!m || !q || !x || !mx) return DYN_LAGRANGE_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return DYN_LAGRANGE_EMODEL;
    const size_t n = m->ncoord;
    if (!finite_n(q, n) || !finite_n(x, n)) return DYN_LAGRANGE_EINVAL;
    const double zero[DYN_MODEL_MAX_COORDS] = {0};
    lag_frame frame[DYN_MODEL_MAX_BODIES];
    dyn_hyperdual_x T;
    dyn_hyperdual_q V;
    body_energies(m, m->nbody, q, x, zero, frame, &T, &V);
    for (size_t i = 0; i < n; i++) mx[i] = T.d[i];
    return DYN_LAGRANGE_OK;
}

int dyn_lagrange_bias(const dyn_model *m, const double *q, const double *qdot, double *h)
{
    if (!h) return DYN_LAGRANGE_EINVAL;
    const double zero[DYN_MODEL_MAX_COORDS] = {0};
    dyn_lagrange_result r;
    int rc = evaluate(m, q, qdot, zero, &r);
    if (rc) return rc;
    for (size_t k = 0; k < m->ncoord; k++) h[k] = r.drive[k];
    return DYN_LAGRANGE_OK;
}

int dyn_lagrange_energy(const dyn_model *m, const double *q, const double *qdot,
                        double *kinetic, double *potential)
{
    if (!kinetic || !potential) return DYN_LAGRANGE_EINVAL;
    const double zero[DYN_MODEL_MAX_COORDS] = {0};
    dyn_lagrange_result r;
    int rc = evaluate(m, q, qdot, zero, &r);
    if (rc) return rc;
    *kinetic = r.kinetic;
    *potential = r.gravity_energy + r.spring_energy;
    return DYN_LAGRANGE_OK;
}
