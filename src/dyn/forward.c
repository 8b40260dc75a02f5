/* forward.c - forward dynamics over gsl_odeiv2 (MODEL.md 8).  The state vector is
 * (q_free, qdot_free); locked and prescribed coordinates are filled in at every
 * right-hand-side evaluation.  See forward.h. */
#include "dyn/forward.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/lagrange.h"

static const char *const fwd_messages[DYN_FORWARD_NSTATUS] = {
    [DYN_FORWARD_OK] = "success",
    [DYN_FORWARD_EINVAL] = "forward: NULL pointer, non-finite number or bad option",
    [DYN_FORWARD_EMODEL] = "forward: invalid model or dynamics not computable",
    [DYN_FORWARD_ENOFREE] = "forward: no free coordinate",
    [DYN_FORWARD_ENOMEM] = "forward: out of memory",
    [DYN_FORWARD_ESINGULAR] = "forward: mass matrix of the free coordinates not positive definite",
    [DYN_FORWARD_ECALLBACK] = "forward: a callback stopped the integration",
    [DYN_FORWARD_ESTEP] = "forward: ODE driver failed (step underflow or step limit)",
};

const char *dyn_forward_strerror(int status)
{
    if (status < 0 || status >= DYN_FORWARD_NSTATUS) return "forward: unknown status";
    return fwd_messages[status];
}

struct dyn_forward {
    dyn_model model;
    size_t n, nfree;
    size_t free_index[DYN_MODEL_MAX_COORDS]; /* the free coordinates, ascending */
    unsigned char is_free[DYN_MODEL_MAX_COORDS];
    double q0[DYN_MODEL_MAX_COORDS];          /* values of locked coordinates */
    dyn_forward_opts opts;
    dyn_forward_prescribe_fn prescribe;
    dyn_forward_applied_fn applied;
    void *ctx;
    double t;
    double *y;                          /* 2 nfree */
    gsl_odeiv2_system sys;
    gsl_odeiv2_driver *driver;
    int error;                          /* why the right-hand side last failed */
};

/* Solves A x = b in place (b becomes x) for a symmetric positive definite n x n A
 * (row-major, overwritten by its Cholesky factor).  Returns 0, or -1 when A is not
 * positive definite.  Written here rather than taken from GSL so a singular state is a
 * status code whatever error handler the program installed. */
static int cholesky_solve(double *a, double *b, size_t n)
{
    for (size_t j = 0; j < n; j++) {
        double d = a[j * n + j];
        for (size_t k = 0; k < j; k++) d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0.0)) return -1;
        d = sqrt(d);
        a[j * n + j] = d;
        for (size_t i = j + 1; i < n; i++) {
            double s = a[i * n + j];
            for (size_t k = 0; k < j; k++) s -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = s / d;
        }
    }
    for (size_t i = 0; i < n; i++) {
        double s = b[i];
        for (size_t k = 0; k < i; k++) s -= a[i * n + k] * b[k];
        b[i] = s / a[i * n + i];
    }
    for (size_t i = n; i-- > 0;) {
        double s = b[i];
        for (size_t k = i + 1; k < n; k++) s -= a[k * n + i] * b[k];
        b[i] = s / a[i * n + i];
    }
    return 0;
}

/* Full q, qdot, qddot (prescribed part) at time t from the free state y. */
static int full_state(dyn_forward *f, double t, const double *y, double *q, double *qdot,
                      double *qddot)
{
    for (size_t k = 0; k < f->n; k++) {
        q[k] = f->q0[k];
        qdot[k] = qddot[k] = 0.0;
    }
    if (f->prescribe && f->prescribe(f->ctx, t, q, qdot, qddot)) return DYN_FORWARD_ECALLBACK;
    for (size_t i = 0; i < f->nfree; i++) {
        const size_t k = f->free_index[i];
        q[k] = y[i];
        qdot[k] = y[f->nfree + i];
        qddot[k] = 0.0;
    }
    return DYN_FORWARD_OK;
}

/* Accelerations of the free coordinates at a full state; qddot's prescribed entries are
 * inputs and its free entries outputs. */
static int free_accel(dyn_forward *f, double t, const double *q, const double *qdot,
                      double *qddot)
{
    const size_t nf = f->nfree;
    double h[DYN_MODEL_MAX_COORDS], mp[DYN_MODEL_MAX_COORDS], col[DYN_MODEL_MAX_COORDS];
    double force[DYN_MODEL_MAX_COORDS] = {0};
    double a[DYN_MODEL_MAX_COORDS * DYN_MODEL_MAX_COORDS], b[DYN_MODEL_MAX_COORDS];
    if (f->applied && f->applied(f->ctx, t, q, qdot, force)) return DYN_FORWARD_ECALLBACK;
    if (dyn_lagrange_bias(&f->model, q, qdot, h)) return DYN_FORWARD_EMODEL;
    /* M_fp qddot_p in one product: the free entries of qddot are zero here. */
    if (dyn_lagrange_mass_times(&f->model, q, qddot, mp)) return DYN_FORWARD_EMODEL;
    for (size_t j = 0; j < nf; j++) {
        double unit[DYN_MODEL_MAX_COORDS] = {0};
        unit[f->free_index[j]] = 1.0;
        if (dyn_lagrange_mass_times(&f->model, q, unit, col)) return DYN_FORWARD_EMODEL;
        for (size_t i = 0; i < nf; i++) a[i * nf + j] = col[f->free_index[i]];
    }
    for (size_t i = 0; i < nf; i++) {
        for (size_t j = i + 1; j < nf; j++) {
            const double s = 0.5 * (a[i * nf + j] + a[j * nf + i]);
            a[i * nf + j] = a[j * nf + i] = s;
        }
        const size_t k = f->free_index[i];
        b[i] = force[k] - h[k] - mp[k];
    }
    if (cholesky_solve(a, b, nf)) return DYN_FORWARD_ESINGULAR;
    for (size_t i = 0; i < nf; i++) qddot[f->free_index[i]] = b[i];
    return DYN_FORWARD_OK;
}

static int rhs(double t, const double y[], double dydt[], void *params)
{
    dyn_forward *f = params;
    double q[DYN_MODEL_MAX_COORDS], qdot[DYN_MODEL_MAX_COORDS], qddot[DYN_MODEL_MAX_COORDS];
    int rc = full_state(f, t, y, q, qdot, qddot);
    if (!rc) rc = free_accel(f, t, q, qdot, qddot);
    if (rc) {
        f->error = rc;
        return GSL_EBADFUNC;
    }
    for (size_t i = 0; i < f->nfree; i++) {
        dydt[i] = y[f->nfree + i];
        dydt[f->nfree + i] = qddot[f->free_index[i]];
    }
    return GSL_SUCCESS;
}

/* The model is valid and every joint centre is fixed: a moving offset is a value at one
 * instant, and integrating through time with it frozen would be silently wrong. */
static int usable(const dyn_model *m)
{
    if (dyn_model_check(m) != DYN_MODEL_OK) return 0;
    for (size_t b = 0; b < m->nbody; b++)
        for (int k = 0; k < 3; k++)
            if (m->body[b].offset_rate[k] != 0.0 || m->body[b].offset_accel[k] != 0.0) return 0;
    return 1;
}

int dyn_forward_alloc(const dyn_model *m, const unsigned char *free_mask,
                      const dyn_forward_opts *opts, dyn_forward **out)
{
    if (!m || !free_mask || !opts || !out) return DYN_FORWARD_EINVAL;
    if (!usable(m)) return DYN_FORWARD_EMODEL;
    if (!(opts->h0 > 0) || !isfinite(opts->h0) || !(opts->epsabs >= 0) ||
        !(opts->epsrel >= 0) || !isfinite(opts->epsabs) || !isfinite(opts->epsrel) ||
        (opts->epsabs == 0 && opts->epsrel == 0))
        return DYN_FORWARD_EINVAL;
    const gsl_odeiv2_step_type *type;
    switch (opts->stepper) {
    case DYN_FORWARD_RK8PD: type = gsl_odeiv2_step_rk8pd; break;
    case DYN_FORWARD_RKF45: type = gsl_odeiv2_step_rkf45; break;
    case DYN_FORWARD_RKCK: type = gsl_odeiv2_step_rkck; break;
    case DYN_FORWARD_MSADAMS: type = gsl_odeiv2_step_msadams; break;
    default: return DYN_FORWARD_EINVAL;
    }
    dyn_forward *f = calloc(1, sizeof *f);
    if (!f) return DYN_FORWARD_ENOMEM;
    f->model = *m;
    f->n = m->ncoord;
    for (size_t k = 0; k < f->n; k++)
        if (free_mask[k]) {
            f->is_free[k] = 1;
            f->free_index[f->nfree++] = k;
        }
    if (f->nfree == 0) {
        free(f);
        return DYN_FORWARD_ENOFREE;
    }
    f->opts = *opts;
    f->y = calloc(2 * f->nfree, sizeof *f->y);
    if (!f->y) {
        free(f);
        return DYN_FORWARD_ENOMEM;
    }
    f->sys.function = rhs;
    f->sys.jacobian = NULL;
    f->sys.dimension = 2 * f->nfree;
    f->sys.params = f;
    f->driver = gsl_odeiv2_driver_alloc_y_new(&f->sys, type, opts->h0, opts->epsabs,
                                              opts->epsrel);
    if (!f->driver) {
        dyn_forward_free(f);
        return DYN_FORWARD_ENOMEM;
    }
    if (opts->max_steps) gsl_odeiv2_driver_set_nmax(f->driver, opts->max_steps);
    *out = f;
    return DYN_FORWARD_OK;
}

void dyn_forward_free(dyn_forward *f)
{
    if (!f) return;
    if (f->driver) gsl_odeiv2_driver_free(f->driver);
    free(f->y);
    free(f);
}

void dyn_forward_set_callbacks(dyn_forward *f, dyn_forward_prescribe_fn prescribe,
                               dyn_forward_applied_fn applied, void *ctx)
{
    if (!f) return;
    f->prescribe = prescribe;
    f->applied = applied;
    f->ctx = ctx;
}

dyn_model *dyn_forward_model(dyn_forward *f)
{
    return f ? &f->model : NULL;
}

double dyn_forward_time(const dyn_forward *f)
{
    return f ? f->t : NAN;
}

int dyn_forward_reset(dyn_forward *f, double t, const double *q, const double *qdot)
{
    if (!f || !q || !qdot || !isfinite(t)) return DYN_FORWARD_EINVAL;
    for (size_t k = 0; k < f->n; k++)
        if (!isfinite(q[k]) || !isfinite(qdot[k])) return DYN_FORWARD_EINVAL;
    memcpy(f->q0, q, f->n * sizeof *q);
    for (size_t i = 0; i < f->nfree; i++) {
        f->y[i] = q[f->free_index[i]];
        f->y[f->nfree + i] = qdot[f->free_index[i]];
    }
    f->t = t;
    if (gsl_odeiv2_driver_reset(f->driver) != GSL_SUCCESS) return DYN_FORWARD_ESTEP;
    return DYN_FORWARD_OK;
}

int dyn_forward_advance(dyn_forward *f, double t1, double *q, double *qdot)
{
    if (!f || !isfinite(t1) || !(t1 > f->t)) return DYN_FORWARD_EINVAL;
    if (!usable(&f->model)) return DYN_FORWARD_EMODEL;
    f->error = DYN_FORWARD_OK;
    /* The model may have changed since the last call: restart the step history. */
    if (gsl_odeiv2_driver_reset(f->driver) != GSL_SUCCESS) return DYN_FORWARD_ESTEP;
    int rc = gsl_odeiv2_driver_apply(f->driver, &f->t, t1, f->y);
    if (rc != GSL_SUCCESS) return f->error ? f->error : DYN_FORWARD_ESTEP;
    double fq[DYN_MODEL_MAX_COORDS], fqd[DYN_MODEL_MAX_COORDS], fqdd[DYN_MODEL_MAX_COORDS];
    rc = full_state(f, f->t, f->y, fq, fqd, fqdd);
    if (rc) return rc;
    if (q) memcpy(q, fq, f->n * sizeof *q);
    if (qdot) memcpy(qdot, fqd, f->n * sizeof *qdot);
    return DYN_FORWARD_OK;
}

int dyn_forward_accel(dyn_forward *f, double t, const double *q, const double *qdot,
                      double *qddot)
{
    if (!f || !q || !qdot || !qddot || !isfinite(t)) return DYN_FORWARD_EINVAL;
    if (!usable(&f->model)) return DYN_FORWARD_EMODEL;
    double fq[DYN_MODEL_MAX_COORDS], fqd[DYN_MODEL_MAX_COORDS], fqdd[DYN_MODEL_MAX_COORDS];
    for (size_t k = 0; k < f->n; k++) {
        if (!isfinite(q[k]) || !isfinite(qdot[k])) return DYN_FORWARD_EINVAL;
        fq[k] = q[k];
        fqd[k] = qdot[k];
        fqdd[k] = 0.0;
    }
    if (f->prescribe) {
        double pq[DYN_MODEL_MAX_COORDS], pqd[DYN_MODEL_MAX_COORDS];
        memcpy(pq, fq, sizeof pq);
        memcpy(pqd, fqd, sizeof pqd);
        if (f->prescribe(f->ctx, t, pq, pqd, fqdd)) return DYN_FORWARD_ECALLBACK;
        for (size_t k = 0; k < f->n; k++)
            if (!f->is_free[k]) {
                fq[k] = pq[k];
                fqd[k] = pqd[k];
            }
    }
    for (size_t k = 0; k < f->n; k++)
        if (f->is_free[k]) fqdd[k] = 0.0;
    int rc = free_accel(f, t, fq, fqd, fqdd);
    if (rc) return rc;
    memcpy(qddot, fqdd, f->n * sizeof *qddot);
    return DYN_FORWARD_OK;
}
