/* newton.c - recursive Newton-Euler dynamics, the independent twin of lagrange.c
 * (MODEL.md 4).  Everything is in lab axes.  Gravity enters as an upward acceleration of
 * the ground (the usual Luh-Walker-Paul device), so the inward pass's forces already hold
 * the weights.  See newton.h. */
#include "dyn/newton.h"

#include <math.h>
#include <string.h>

static const char *const ne_messages[DYN_NEWTON_NSTATUS] = {
    [DYN_NEWTON_OK] = "success",
    [DYN_NEWTON_EINVAL] = "newton: NULL pointer or non-finite state",
    [DYN_NEWTON_EMODEL] = "newton: invalid model",
};

const char *dyn_newton_strerror(int status)
{
    if (status < 0 || status >= DYN_NEWTON_NSTATUS) return "newton: unknown status";
    return ne_messages[status];
}

typedef struct {
    double R[3][3];   /* lab <- body */
    double p[3];      /* origin */
    double w[3], dw[3];
    double v[3], a[3]; /* velocity and acceleration of the origin (a includes -g) */
} ne_frame;

/* Where each primitive's axis sits, for the projection of the joint wrench. */
typedef struct {
    double u[3];  /* axis in the lab */
    double at[3]; /* a point on it */
} ne_axis;

static void cross(const double a[3], const double b[3], double out[3])
{
    const double x = a[1] * b[2] - a[2] * b[1];
    const double y = a[2] * b[0] - a[0] * b[2];
    const double z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void rotate(const double R[3][3], const double x[3], double out[3])
{
    for (int r = 0; r < 3; r++) out[r] = R[r][0] * x[0] + R[r][1] * x[1] + R[r][2] * x[2];
}

/* Adds the acceleration of a point at r from the origin of a frame turning at w, dw. */
static void add_rigid_accel(const double w[3], const double dw[3], const double r[3],
                            double a[3])
{
    double t[3], wr[3];
    cross(dw, r, t);
    cross(w, r, wr);
    for (int k = 0; k < 3; k++) a[k] += t[k];
    cross(w, wr, t);
    for (int k = 0; k < 3; k++) a[k] += t[k];
}

static int finite_n(const double *x, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (!isfinite(x[k])) return 0;
    return 1;
}

/* A body of mass `mass` (com and inertia from *body) in frame f: its inertial force m aG and
 * moment about its origin. */
static void body_wrench(const dyn_model_body *body, double mass, const ne_frame *f, double fb[3], double nbm[3])
{
    double rc[3], ag[3];
    rotate(f->R, body->com, rc);
    memcpy(ag, f->a, sizeof ag);
    add_rigid_accel(f->w, f->dw, rc, ag);
    /* I in the lab is R diag(I) R'; apply it as R (I (R' x)). */
    double wl[3], dwl[3], iw[3], idw[3], t[3];
    for (int k = 0; k < 3; k++) {
        wl[k] = f->R[0][k] * f->w[0] + f->R[1][k] * f->w[1] + f->R[2][k] * f->w[2];
        dwl[k] = f->R[0][k] * f->dw[0] + f->R[1][k] * f->dw[1] + f->R[2][k] * f->dw[2];
        wl[k] *= body->inertia[k];
        dwl[k] *= body->inertia[k];
    }
    rotate(f->R, wl, iw);
    rotate(f->R, dwl, idw);
    cross(f->w, iw, t);
    for (int k = 0; k < 3; k++) {
        fb[k] = mass * ag[k];
        nbm[k] = idw[k] + t[k];
    }
    cross(rc, fb, t);
    for (int k = 0; k < 3; k++) nbm[k] += t[k];
}

/* Outward: kinematics of every frame into fr and ax, then each body's m aG and its moment
 * into fb and nbm. */
static void outward(const dyn_model *m, const double *q, const double *qdot, const double *qddot,
                    ne_frame *fr, ne_axis (*ax)[DYN_MODEL_MAX_PRIMS], double (*fb)[3], double (*nbm)[3])
{
    for (size_t b = 0; b < m->nbody; b++) {
        const dyn_model_body *body = &m->body[b];
        ne_frame f;
        if (body->parent == DYN_MODEL_GROUND) {
            memset(&f, 0, sizeof f);
            for (int k = 0; k < 3; k++) {
                f.R[k][k] = 1.0;
                f.a[k] = -m->gravity[k];
            }
        } else {
            f = fr[body->parent];
        }
        /* To the joint origin; a moving joint centre adds its own velocity and the
         * relative and Coriolis accelerations of a point moving in a turning frame. */
        double r[3], rd[3], rdd[3], wr[3], wrd[3];
        rotate(f.R, body->offset, r);
        rotate(f.R, body->offset_rate, rd);
        rotate(f.R, body->offset_accel, rdd);
        for (int k = 0; k < 3; k++) f.p[k] += r[k];
        cross(f.w, r, wr);
        for (int k = 0; k < 3; k++) f.v[k] += wr[k] + rd[k];
        add_rigid_accel(f.w, f.dw, r, f.a);
        cross(f.w, rd, wrd);
        for (int k = 0; k < 3; k++) f.a[k] += 2.0 * wrd[k] + rdd[k];

        for (size_t j = 0; j < body->nprim; j++) {
            const dyn_model_prim *pr = &body->prim[j];
            const size_t c = pr->coord;
            const double s = pr->sign;
            double u[3] = {f.R[0][pr->axis], f.R[1][pr->axis], f.R[2][pr->axis]};
            memcpy(ax[b][j].u, u, sizeof u);
            memcpy(ax[b][j].at, f.p, sizeof f.p);
            if (pr->kind == DYN_MODEL_PRIM_ROT) {
                double wrel[3], t[3];
                for (int k = 0; k < 3; k++) wrel[k] = u[k] * s * qdot[c];
                cross(f.w, wrel, t);
                for (int k = 0; k < 3; k++) {
                    f.dw[k] += t[k] + u[k] * s * qddot[c];
                    f.w[k] += wrel[k];
                }
                const int i = (pr->axis + 1) % 3, jj = (pr->axis + 2) % 3;
                const double cs = cos(s * q[c]), sn = sin(s * q[c]);
                for (int k = 0; k < 3; k++) {
                    const double ci = f.R[k][i], cj = f.R[k][jj];
                    f.R[k][i] = cs * ci + sn * cj;
                    f.R[k][jj] = -sn * ci + cs * cj;
                }
            } else {
                double d[3], t[3], vrel[3];
                for (int k = 0; k < 3; k++) {
                    d[k] = u[k] * s * q[c];
                    vrel[k] = u[k] * s * qdot[c];
                }
                add_rigid_accel(f.w, f.dw, d, f.a);
                cross(f.w, vrel, t);
                for (int k = 0; k < 3; k++) f.a[k] += 2.0 * t[k] + u[k] * s * qddot[c];
                cross(f.w, d, t);
                for (int k = 0; k < 3; k++) {
                    f.v[k] += t[k] + vrel[k];
                    f.p[k] += d[k];
                }
            }
        }
        fr[b] = f;
        body_wrench(body, body->mass, &f, fb[b], nbm[b]);
    }
}

/* Inward: each body's joint carries its own wrench plus its children's; then Q. */
static void inward(const dyn_model *m, const ne_frame *fr, ne_axis (*ax)[DYN_MODEL_MAX_PRIMS], double (*fb)[3],
                   double (*nbm)[3], dyn_newton_result *out)
{
    const size_t n = m->ncoord, nb = m->nbody;
    memset(out, 0, sizeof *out);
    out->ncoord = n;
    out->nbody = nb;
    memcpy(out->force, fb, nb * sizeof fb[0]);
    memcpy(out->moment, nbm, nb * sizeof nbm[0]);
    for (size_t b = 0; b < nb; b++) {
        memcpy(out->rot[b], fr[b].R, sizeof fr[b].R);
        memcpy(out->origin[b], fr[b].p, sizeof fr[b].p);
        memcpy(out->origin_vel[b], fr[b].v, sizeof fr[b].v);
        memcpy(out->omega[b], fr[b].w, sizeof fr[b].w);
    }
    for (size_t b = nb; b-- > 0;) {
        const int parent = m->body[b].parent;
        if (parent != DYN_MODEL_GROUND) {
            double arm[3], t[3];
            for (int k = 0; k < 3; k++) arm[k] = fr[b].p[k] - fr[parent].p[k];
            cross(arm, out->force[b], t);
            for (int k = 0; k < 3; k++) {
                out->force[parent][k] += out->force[b][k];
                out->moment[parent][k] += out->moment[b][k] + t[k];
            }
        }
    }
    for (size_t b = 0; b < nb; b++) {
        const dyn_model_body *body = &m->body[b];
        for (size_t j = 0; j < body->nprim; j++) {
            const dyn_model_prim *pr = &body->prim[j];
            double qk;
            if (pr->kind == DYN_MODEL_PRIM_ROT) {
                double arm[3], t[3], nk[3];
                for (int k = 0; k < 3; k++) arm[k] = fr[b].p[k] - ax[b][j].at[k];
                cross(arm, out->force[b], t);
                for (int k = 0; k < 3; k++) nk[k] = out->moment[b][k] + t[k];
                qk = dot(ax[b][j].u, nk);
            } else {
                qk = dot(ax[b][j].u, out->force[b]);
            }
            out->q[pr->coord] += pr->sign * qk;
        }
    }
}

static int check_state(const dyn_model *m, const double *q, const double *qdot, const double *qddot, const void *out)
{
    if (!m || !q || !qdot || !qddot || !out) return DYN_NEWTON_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return DYN_NEWTON_EMODEL;
    const size_t n = m->ncoord;
    if (!finite_n(q, n) || !finite_n(qdot, n) || !finite_n(qddot, n)) return DYN_NEWTON_EINVAL;
    return DYN_NEWTON_OK;
}

int dyn_newton_inverse(const dyn_model *m, const double *q, const double *qdot,
                       const double *qddot, dyn_newton_result *out)
{
    int rc = check_state(m, q, qdot, qddot, out);
    if (rc) return rc;
    ne_frame fr[DYN_MODEL_MAX_BODIES];
    ne_axis ax[DYN_MODEL_MAX_BODIES][DYN_MODEL_MAX_PRIMS];
    double fb[DYN_MODEL_MAX_BODIES][3], nbm[DYN_MODEL_MAX_BODIES][3]; /* inertial wrench, about origin */
    outward(m, q, qdot, qddot, fr, ax, fb, nbm);
    inward(m, fr, ax, fb, nbm, out);
    return DYN_NEWTON_OK;
}

int dyn_newton_inverse_pair(const dyn_model *m, double last_mass, const double *q, const double *qdot,
                            const double *qddot, dyn_newton_result out[2])
{
    int rc = check_state(m, q, qdot, qddot, out);
    if (rc) return rc;
    if (!(isfinite(last_mass) && last_mass >= 0.0)) return DYN_NEWTON_EINVAL;
    if (m->nbody == 0) return DYN_NEWTON_EMODEL;
    ne_frame fr[DYN_MODEL_MAX_BODIES];
    ne_axis ax[DYN_MODEL_MAX_BODIES][DYN_MODEL_MAX_PRIMS];
    double fb[DYN_MODEL_MAX_BODIES][3], nbm[DYN_MODEL_MAX_BODIES][3];
    outward(m, q, qdot, qddot, fr, ax, fb, nbm);
    inward(m, fr, ax, fb, nbm, &out[0]);
    /* The last body has no children: only its own wrench changes with its mass. */
    const size_t last = m->nbody - 1;
    body_wrench(&m->body[last], last_mass, &fr[last], fb[last], nbm[last]);
    inward(m, fr, ax, fb, nbm, &out[1]);
    return DYN_NEWTON_OK;
}
