/* ghjc.c - glenohumeral joint centre of MODEL.md 2: functional sphere fit of the EJC in
 * the shoulder-cluster frame (GSL trust-region least squares), offset fallback, and the
 * cluster- and trunk-frame expressions.  The contract is in ghjc.h. */
#include "kin/ghjc.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "kin/vec3.h"

static const char *const ghjc_msg[KIN_GHJC_NSTATUS] = {
    [KIN_GHJC_OK] = "success",
    [KIN_GHJC_EARG] = "invalid argument (NULL pointer, option or parameter)",
    [KIN_GHJC_ENAN] = "non-finite input value",
    [KIN_GHJC_EGEOM] = "degenerate shoulder cluster (coincident or collinear markers)",
    [KIN_GHJC_EFEW] = "too few usable frames",
    [KIN_GHJC_EMOTION] = "too little motion: the functional fit is ill-conditioned",
    [KIN_GHJC_ENOCONV] = "the least-squares fit did not converge",
    [KIN_GHJC_ENOMEM] = "out of memory",
};

const char *kin_ghjc_strerror(int status)
{
    if (status < 0 || status >= KIN_GHJC_NSTATUS || !ghjc_msg[status])
        return "unknown kin_ghjc status";
    return ghjc_msg[status];
}

static int finite3(const double a[3])
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

int kin_ghjc_cluster_frame(const double rsaa[3], const double rsac[3], const double rspc[3],
                           const kin_frames_tol *tol, kin_frames_frame *cluster)
{
    const kin_frames_tol def = KIN_FRAMES_TOL_DEFAULT;
    if (!tol)
        tol = &def;
    if (!rsaa || !rsac || !rspc || !cluster || !(tol->min_len > 0.0) ||
        !isfinite(tol->min_len) || !(tol->min_sin > 0.0) || !(tol->min_sin < 1.0))
        return KIN_GHJC_EARG;
    if (!finite3(rsaa) || !finite3(rsac) || !finite3(rspc))
        return KIN_GHJC_ENAN;
    double a[3], b[3], x[3], y[3], z[3];
    for (int k = 0; k < 3; k++) {
        a[k] = rsaa[k] - rsac[k];
        b[k] = rspc[k] - rsac[k];
    }
    double na = sqrt(kin_vec3_dot(a, a)), nb = sqrt(kin_vec3_dot(b, b));
    if (!(na >= tol->min_len) || !(nb >= tol->min_len))
        return KIN_GHJC_EGEOM;
    z[0] = a[1] * b[2] - a[2] * b[1];
    z[1] = a[2] * b[0] - a[0] * b[2];
    z[2] = a[0] * b[1] - a[1] * b[0];
    double nz = sqrt(kin_vec3_dot(z, z));
    if (!(nz >= tol->min_sin * na * nb))
        return KIN_GHJC_EGEOM;
    for (int k = 0; k < 3; k++) {
        x[k] = a[k] / na;
        z[k] /= nz;
    }
    y[0] = z[1] * x[2] - z[2] * x[1];
    y[1] = z[2] * x[0] - z[0] * x[2];
    y[2] = z[0] * x[1] - z[1] * x[0];
    for (int r = 0; r < 3; r++) {
        cluster->R[3 * r] = x[r];
        cluster->R[3 * r + 1] = y[r];
        cluster->R[3 * r + 2] = z[r];
    }
    memcpy(cluster->o, rsac, sizeof cluster->o);
    return KIN_GHJC_OK;
}

/* Data of the least-squares callbacks: the EJC positions in the cluster frame. */
struct sphere_data {
    const double *e;  /* n x 3 */
    size_t n;
};

/* Residuals f_i = |p - e_i| - r for x = (p, r). */
static int sphere_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    const struct sphere_data *d = params;
    const double p[3] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1), gsl_vector_get(x, 2)};
    double r = gsl_vector_get(x, 3);
    for (size_t i = 0; i < d->n; i++) {
        const double *ei = d->e + 3 * i;
        gsl_vector_set(f, i, hypot(hypot(p[0] - ei[0], p[1] - ei[1]), p[2] - ei[2]) - r);
    }
    return GSL_SUCCESS;
}

static int sphere_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    const struct sphere_data *d = params;
    const double p[3] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1), gsl_vector_get(x, 2)};
    for (size_t i = 0; i < d->n; i++) {
        const double *ei = d->e + 3 * i;
        double v[3] = {p[0] - ei[0], p[1] - ei[1], p[2] - ei[2]};
        double len = sqrt(kin_vec3_dot(v, v));
        for (int k = 0; k < 3; k++)
            /* At the centre itself the distance has no gradient; 0 keeps J finite. */
            gsl_matrix_set(J, i, (size_t)k, len > 0.0 ? v[k] / len : 0.0);
        gsl_matrix_set(J, i, 3, -1.0);
    }
    return GSL_SUCCESS;
}

/* Algebraic sphere fit: |e - c|^2 = 2 (e - c).p' + k in centred coordinates (c the mean),
 * solved by SVD so that a degenerate point set gives a small singular value instead of an
 * error.  Writes the start centre and radius and the ratio of smallest to largest singular
 * value (0 when degenerate). */
static int algebraic_fit(const double *e, size_t n, double p[3], double *r, double *ratio)
{
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += e[3 * i + k] / (double)n;
    gsl_matrix *A = gsl_matrix_alloc(n, 4);
    gsl_matrix *V = gsl_matrix_alloc(4, 4);
    gsl_vector *S = gsl_vector_alloc(4), *work = gsl_vector_alloc(4);
    gsl_vector *b = gsl_vector_alloc(n), *sol = gsl_vector_alloc(4);
    int st = KIN_GHJC_OK;
    if (!A || !V || !S || !work || !b || !sol) {
        st = KIN_GHJC_ENOMEM;
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        double d[3] = {e[3 * i] - c[0], e[3 * i + 1] - c[1], e[3 * i + 2] - c[2]};
        for (int k = 0; k < 3; k++)
            gsl_matrix_set(A, i, (size_t)k, 2.0 * d[k]);
        gsl_matrix_set(A, i, 3, 1.0);
        gsl_vector_set(b, i, kin_vec3_dot(d, d));
    }
    gsl_linalg_SV_decomp(A, V, S, work);
    double smax = gsl_vector_get(S, 0), smin = gsl_vector_get(S, 3);
    *ratio = smax > 0.0 ? smin / smax : 0.0;
    if (!(smin > 1e-12 * smax)) {
        p[0] = c[0], p[1] = c[1], p[2] = c[2];
        *r = 0.0;
        goto out;
    }
    gsl_linalg_SV_solve(A, V, S, b, sol);
    double q[3] = {gsl_vector_get(sol, 0), gsl_vector_get(sol, 1), gsl_vector_get(sol, 2)};
    double k2 = gsl_vector_get(sol, 3) + kin_vec3_dot(q, q);
    for (int k = 0; k < 3; k++)
        p[k] = c[k] + q[k];
    *r = k2 > 0.0 ? sqrt(k2) : 0.0;
out:
    gsl_matrix_free(A);
    gsl_matrix_free(V);
    gsl_vector_free(S);
    gsl_vector_free(work);
    gsl_vector_free(b);
    gsl_vector_free(sol);
    return st;
}

/* Fills fit from the solver's state: centre, radius, rms, rcond, se. */
static int fit_report(gsl_multifit_nlinear_workspace *w, size_t n, kin_ghjc_fit *fit)
{
    const gsl_vector *x = gsl_multifit_nlinear_position(w);
    const gsl_vector *f = gsl_multifit_nlinear_residual(w);
    for (size_t k = 0; k < 3; k++)
        fit->centre[k] = gsl_vector_get(x, k);
    fit->radius = gsl_vector_get(x, 3);
    double ss;
    gsl_blas_ddot(f, f, &ss);
    fit->rms = sqrt(ss / (double)n);
    double rc = 0.0;
    if (gsl_multifit_nlinear_rcond(&rc, w) != GSL_SUCCESS || !isfinite(rc))
        rc = 0.0;
    fit->rcond = rc;
    fit->se = INFINITY;
    if (rc > 0.0) {
        gsl_matrix *C = gsl_matrix_alloc(4, 4);
        if (!C)
            return KIN_GHJC_ENOMEM;
        gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, C);
        double s2 = ss / (double)(n - 4);
        fit->se = sqrt(s2 * (gsl_matrix_get(C, 0, 0) + gsl_matrix_get(C, 1, 1) +
                             gsl_matrix_get(C, 2, 2)));
        gsl_matrix_free(C);
    }
    return KIN_GHJC_OK;
}

/* Whether the solver's point is a minimum to rounding: the gradient J^T f is within 1e-10
 * of |J| |f| (zero with zero residual).  The driver's tests can miss such a point: once the
 * cost stops falling in its last digits, the steps it tries fail until max_iter. */
static int stationary(gsl_multifit_nlinear_workspace *w)
{
    const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    const gsl_vector *f = gsl_multifit_nlinear_residual(w);
    double g[4] = {0, 0, 0, 0}, jj = 0.0;
    for (size_t i = 0; i < J->size1; i++)
        for (size_t k = 0; k < 4; k++) {
            double v = gsl_matrix_get(J, i, k);
            g[k] += v * gsl_vector_get(f, i);
            jj += v * v;
        }
    double fn = gsl_blas_dnrm2(f), gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2] + g[3] * g[3]);
    return isfinite(gn) && gn <= 1e-10 * sqrt(jj) * fn;
}

/* The sphere through the m points e (n x 3): the algebraic fit as the start, then the
 * trust-region refinement.  Zero residual at the start is the exact answer: GSL's driver
 * then finds no step that lowers the cost and reports GSL_EMAXITER with info GSL_ENOPROG on
 * its first iteration, which is convergence here (the point is a minimum to rounding), not a
 * failure; so is any point where stationary() holds when the driver stops.  Fills fit (all
 * but n_used, n_skipped). */
static int sphere_fit(const double *e, size_t m, const kin_ghjc_opts *opts, kin_ghjc_fit *fit)
{
    double p0[4], ratio;
    int st = algebraic_fit(e, m, p0, &p0[3], &ratio);
    if (st)
        return st;
    if (!(ratio > 0.0)) {
        /* Points on a line or a circle through a plane: no unique sphere. */
        for (int k = 0; k < 3; k++)
            fit->centre[k] = p0[k];
        fit->radius = p0[3];
        fit->rms = fit->se = INFINITY;
        return KIN_GHJC_EMOTION;
    }

    struct sphere_data data = {e, m};
    gsl_multifit_nlinear_fdf fdf = {0};
    fdf.f = sphere_f;
    fdf.df = sphere_df;
    fdf.n = m;
    fdf.p = 4;
    fdf.params = &data;
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, m, 4);
    if (!w)
        return KIN_GHJC_ENOMEM;
    gsl_vector_view x0 = gsl_vector_view_array(p0, 4);
    int info = 0;
    int gs = gsl_multifit_nlinear_init(&x0.vector, &fdf, w);
    if (gs == GSL_SUCCESS)
        gs = gsl_multifit_nlinear_driver(opts->max_iter, opts->xtol, opts->gtol, opts->ftol,
                                         NULL, NULL, &info, w);
    fit->n_iter = gsl_multifit_nlinear_niter(w);
    int no_better_step = gs == GSL_ENOPROG || (gs == GSL_EMAXITER && info == GSL_ENOPROG);
    st = (gs == GSL_SUCCESS || no_better_step || stationary(w)) ? KIN_GHJC_OK : KIN_GHJC_ENOCONV;
    int rs = fit_report(w, m, fit);
    if (rs)
        st = rs;
    else if (!st && !(fit->radius > 0.0))
        st = KIN_GHJC_ENOCONV;
    else if (!st && fit->rcond < opts->min_rcond)
        st = KIN_GHJC_EMOTION;
    gsl_multifit_nlinear_free(w);
    return st;
}

int kin_ghjc_functional(const double *rsaa, const double *rsac, const double *rspc,
                        const double *ejc, size_t n, const kin_ghjc_opts *opts,
                        kin_ghjc_fit *fit)
{
    const kin_ghjc_opts def = KIN_GHJC_OPTS_DEFAULT;
    if (!opts)
        opts = &def;
    if (!rsaa || !rsac || !rspc || !ejc || !fit || opts->min_frames < 5 ||
        !(opts->min_rcond >= 0.0) || opts->max_iter == 0 || !(opts->xtol >= 0.0) ||
        !(opts->gtol >= 0.0) || !(opts->ftol >= 0.0) || n > SIZE_MAX / (3 * sizeof(double)))
        return KIN_GHJC_EARG;
    memset(fit, 0, sizeof *fit);
    double *e = malloc((n ? n : 1) * 3 * sizeof *e);
    if (!e)
        return KIN_GHJC_ENOMEM;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        kin_frames_frame cl;
        const double *ej = ejc + 3 * i;
        if (!finite3(ej) ||
            kin_ghjc_cluster_frame(rsaa + 3 * i, rsac + 3 * i, rspc + 3 * i, &opts->tol, &cl))
            continue;
        /* e = R^T (EJC - o): the elbow centre seen from the cluster. */
        double d[3] = {ej[0] - cl.o[0], ej[1] - cl.o[1], ej[2] - cl.o[2]};
        for (int k = 0; k < 3; k++)
            e[3 * m + k] = cl.R[k] * d[0] + cl.R[3 + k] * d[1] + cl.R[6 + k] * d[2];
        m++;
    }
    fit->n_used = m;
    fit->n_skipped = n - m;
    if (m < opts->min_frames) {
        free(e);
        return KIN_GHJC_EFEW;
    }

    int st = sphere_fit(e, m, opts, fit);
    free(e);
    return st;
}

int kin_ghjc_offset(const double rsac[3], const double ejc[3], const double z_trunk[3],
                    double factor, double ghjc[3])
{
    if (!rsac || !ejc || !z_trunk || !ghjc || !(factor > 0.0) || !isfinite(factor))
        return KIN_GHJC_EARG;
    if (!finite3(rsac) || !finite3(ejc) || !finite3(z_trunk))
        return KIN_GHJC_ENAN;
    if (fabs(kin_vec3_dot(z_trunk, z_trunk) - 1.0) > 1e-6)
        return KIN_GHJC_EARG;
    double d[3] = {rsac[0] - ejc[0], rsac[1] - ejc[1], rsac[2] - ejc[2]};
    double off = factor * sqrt(kin_vec3_dot(d, d));
    for (int k = 0; k < 3; k++)
        ghjc[k] = rsac[k] - off * z_trunk[k];
    return KIN_GHJC_OK;
}

int kin_ghjc_place(const kin_frames_frame *f, const double p[3], double out[3])
{
    if (!f || !p || !out)
        return KIN_GHJC_EARG;
    if (!finite3(f->o) || !finite3(p))
        return KIN_GHJC_ENAN;
    for (int k = 0; k < 9; k++)
        if (!isfinite(f->R[k]))
            return KIN_GHJC_ENAN;
    for (int r = 0; r < 3; r++)
        out[r] = f->o[r] + f->R[3 * r] * p[0] + f->R[3 * r + 1] * p[1] + f->R[3 * r + 2] * p[2];
    return KIN_GHJC_OK;
}

int kin_ghjc_trunk_mean(const kin_frames_frame *trunk, const double *ghjc, size_t n,
                        double p_trunk[3], size_t *n_used)
{
    if (!trunk || !ghjc || !p_trunk)
        return KIN_GHJC_EARG;
    double s[3] = {0, 0, 0};
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        const kin_frames_frame *t = trunk + i;
        const double *g = ghjc + 3 * i;
        int ok = finite3(g) && finite3(t->o);
        for (int k = 0; ok && k < 9; k++)
            ok = isfinite(t->R[k]);
        if (!ok)
            continue;
        double d[3] = {g[0] - t->o[0], g[1] - t->o[1], g[2] - t->o[2]};
        for (int k = 0; k < 3; k++)
            s[k] += t->R[k] * d[0] + t->R[3 + k] * d[1] + t->R[6 + k] * d[2];
        used++;
    }
    if (n_used)
        *n_used = used;
    if (used == 0)
        return KIN_GHJC_EFEW;
    for (int k = 0; k < 3; k++)
        p_trunk[k] = s[k] / (double)used;
    return KIN_GHJC_OK;
}
