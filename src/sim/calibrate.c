/* calibrate.c - muscle constants by bounded nonlinear least squares over
 * gsl_multifit_nlinear (MODEL.md 8).  See calibrate.h for the transform and the standard
 * errors. */
#include "sim/calibrate.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dyn/lagrange.h"

static const char *const cal_messages[SIM_CALIBRATE_NSTATUS] = {
    [SIM_CALIBRATE_OK] = "success",
    [SIM_CALIBRATE_EINVAL] = "calibrate: NULL pointer, non-finite input or bad option",
    [SIM_CALIBRATE_ENOMEM] = "calibrate: out of memory",
    [SIM_CALIBRATE_EPARAM] = "calibrate: parameter names a missing muscle, field or switch, or repeats",
    [SIM_CALIBRATE_EBOUNDS] = "calibrate: bounds not ordered, not finite or negative, or the initial "
                    "value not strictly inside",
    [SIM_CALIBRATE_EDOF] = "calibrate: fewer usable residuals than parameters",
    [SIM_CALIBRATE_ETARGET] = "calibrate: target names a missing muscle or coordinate",
    [SIM_CALIBRATE_ESIM] = "calibrate: the simulation failed for a candidate parameter set",
    [SIM_CALIBRATE_ENOCONV] = "calibrate: the fit did not converge",
};

const char *sim_calibrate_strerror(int status)
{
    if (status < 0 || status >= SIM_CALIBRATE_NSTATUS) return "calibrate: unknown status";
    return cal_messages[status];
}

enum { MODE_MOTION, MODE_MOMENTS };

typedef struct {
    int mode;
    dyn_model work;                      /* the model with the candidate base laws */
    sim_simulate_switch sw[SIM_SIMULATE_MAX_SWITCHES];     /* the switches with the candidate phase laws */
    size_t nsw;
    const sim_calibrate_param *params;
    size_t np;
    /* motion */
    sim_simulate_config cfg;
    const double *t, *q_meas;
    size_t nframe;
    double *q_sim;
    /* moments */
    const sim_calibrate_target *targets;
    size_t ntarget;
    const double *target_values;
    double *len, *vel, *arm;             /* nframe x nmuscle, nframe x nmuscle, nframe x ntarget */
    int *law_of;                         /* nframe x nmuscle: -1 base, else switch index */
    const double *weights;               /* per free coordinate (motion, ncoord entries) or
                                            per target (moments); NULL = all 1 */
    int sim_simulate_status;
} sim_calibrate_ctx;

static double logistic(double u)
{
    return u >= 0 ? 1.0 / (1.0 + exp(-u)) : exp(u) / (1.0 + exp(u));
}

static double to_p(const sim_calibrate_param *p, double u)
{
    return p->lower + (p->upper - p->lower) * logistic(u);
}

static double dp_du(const sim_calibrate_param *p, double u)
{
    const double s = logistic(u);
    return (p->upper - p->lower) * s * (1.0 - s);
}

static double to_u(const sim_calibrate_param *p, double v)
{
    return log((v - p->lower) / (p->upper - p->lower)) -
           log((p->upper - v) / (p->upper - p->lower));
}

static void set_params(sim_calibrate_ctx *c, const gsl_vector *x)
{
    for (size_t j = 0; j < c->np; j++) {
        const sim_calibrate_param *p = &c->params[j];
        dyn_muscle_law *law =
            p->phase < 0 ? &c->work.muscle[p->muscle].law : &c->sw[p->phase].law;
        const double v = to_p(p, gsl_vector_get(x, j));
        if (p->field == SIM_CALIBRATE_K1) law->k1 = v;
        else if (p->field == SIM_CALIBRATE_K2) law->k2 = v;
        else law->mu = v;
    }
}

static int resid_motion(sim_calibrate_ctx *c, gsl_vector *f)
{
    sim_simulate_report rep;
    const size_t n = c->work.ncoord;
    int rc = sim_simulate_run(&c->work, &c->cfg, c->t, c->nframe, c->q_meas, c->q_sim, NULL, &rep);
    if (rc) {
        c->sim_simulate_status = rc;
        return GSL_EBADFUNC;
    }
    size_t r = 0;
    for (size_t i = 1; i < c->nframe; i++)
        for (size_t k = 0; k < n; k++)
            if (c->cfg.free_mask[k]) {
                const double sw = c->weights ? sqrt(c->weights[k]) : 1.0;
                gsl_vector_set(f, r++, sw * (c->q_sim[i * n + k] - c->q_meas[i * n + k]));
            }
    return GSL_SUCCESS;
}

static int resid_moments(sim_calibrate_ctx *c, gsl_vector *f)
{
    const size_t nm = c->work.nmuscle;
    for (size_t i = 0; i < c->nframe; i++)
        for (size_t j = 0; j < c->ntarget; j++) {
            const double target = c->target_values[i * c->ntarget + j];
            const size_t mu = c->targets[j].muscle;
            double r = 0.0;
            if (isfinite(target)) {
                const int s = c->law_of[i * nm + mu];
                const dyn_muscle_law *law = s < 0 ? &c->work.muscle[mu].law : &c->sw[s].law;
                const double tension =
                    dyn_muscle_tension(law, c->len[i * nm + mu], c->vel[i * nm + mu], NULL, NULL);
                r = -tension * c->arm[i * c->ntarget + j] - target;
                if (c->weights) r *= sqrt(c->weights[j]);
            }
            gsl_vector_set(f, i * c->ntarget + j, r);
        }
    return GSL_SUCCESS;
}

static int resid(const gsl_vector *x, void *params, gsl_vector *f)
{
    sim_calibrate_ctx *c = params;
    for (size_t j = 0; j < c->np; j++)
        if (!isfinite(gsl_vector_get(x, j))) return GSL_EBADFUNC;
    set_params(c, x);
    return c->mode == MODE_MOTION ? resid_motion(c, f) : resid_moments(c, f);
}

static int check_params(const dyn_model *m, const sim_simulate_switch *sw, size_t nsw,
                        const sim_calibrate_param *params, size_t np)
{
    if (!np || np > SIM_CALIBRATE_MAX_PARAMS || !params) return SIM_CALIBRATE_EPARAM;
    for (size_t j = 0; j < np; j++) {
        const sim_calibrate_param *p = &params[j];
        if (p->muscle >= m->nmuscle || p->field < SIM_CALIBRATE_K1 || p->field > SIM_CALIBRATE_MU || p->phase < -1 ||
            (p->phase >= 0 && ((size_t)p->phase >= nsw || sw[p->phase].muscle != p->muscle)))
            return SIM_CALIBRATE_EPARAM;
        for (size_t i = 0; i < j; i++)
            if (params[i].muscle == p->muscle && params[i].field == p->field &&
                params[i].phase == p->phase)
                return SIM_CALIBRATE_EPARAM;
        if (!isfinite(p->lower) || !isfinite(p->upper) || !isfinite(p->initial) ||
            p->lower < 0 || !(p->lower < p->upper) || !(p->initial > p->lower) ||
            !(p->initial < p->upper))
            return SIM_CALIBRATE_EBOUNDS;
    }
    return SIM_CALIBRATE_OK;
}

static int check_opts(const sim_calibrate_opts *o)
{
    return o->max_iter > 0 && o->xtol > 0 && o->gtol > 0 && o->ftol > 0 && o->fd_step > 0 &&
           isfinite(o->xtol) && isfinite(o->gtol) && isfinite(o->ftol) && isfinite(o->fd_step);
}

/* sqrt of the weight of residual i (the order of resid_motion / resid_moments). */
static double residual_weight_sqrt(const sim_calibrate_ctx *c, size_t i)
{
    if (!c->weights) return 1.0;
    if (c->mode == MODE_MOMENTS) return sqrt(c->weights[i % c->ntarget]);
    size_t nfree = 0, j = 0;
    for (size_t k = 0; k < c->work.ncoord; k++) nfree += c->cfg.free_mask[k] != 0;
    const size_t which = i % nfree;
    for (size_t k = 0; k < c->work.ncoord; k++)
        if (c->cfg.free_mask[k] && j++ == which) return sqrt(c->weights[k]);
    return 1.0;
}

/* The solver and the report; c is set up, nresid residuals of which nuse count. */
static int solve(sim_calibrate_ctx *c, size_t nresid, size_t nuse, const sim_calibrate_opts *opts, sim_calibrate_report *rep,
                 dyn_model *fitted, sim_simulate_switch *fitted_switches, double *residuals)
{
    const size_t np = c->np;
    rep->nparam = np;
    rep->nresid = nresid;
    if (nuse <= np) return SIM_CALIBRATE_EDOF;
    rep->dof = nuse - np;

    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    /* Geodesic acceleration: motion fits run along narrow curved valleys (stiffness and
     * damping trade against each other), where plain LM crawls; the acceleration's second
     * directional derivative comes from one more residual evaluation (fvv NULL). */
    fp.trs = gsl_multifit_nlinear_trs_lmaccel;
    fp.fdtype = GSL_MULTIFIT_NLINEAR_CTRDIFF;
    fp.h_df = opts->fd_step;
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = resid;
    fdf.df = NULL; /* finite differences: the motion residuals come from an integrator */
    fdf.fvv = NULL;
    fdf.n = nresid;
    fdf.p = np;
    fdf.params = c;
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, nresid, np);
    gsl_vector *x = gsl_vector_alloc(np);
    gsl_matrix *cov = gsl_matrix_alloc(np, np);
    if (!w || !x || !cov) {
        if (w) gsl_multifit_nlinear_free(w);
        if (x) gsl_vector_free(x);
        if (cov) gsl_matrix_free(cov);
        return SIM_CALIBRATE_ENOMEM;
    }
    for (size_t j = 0; j < np; j++) gsl_vector_set(x, j, to_u(&c->params[j], c->params[j].initial));
    int rc = SIM_CALIBRATE_OK;
    int gs = gsl_multifit_nlinear_init(x, &fdf, w);
    if (gs) {
        rc = c->sim_simulate_status ? SIM_CALIBRATE_ESIM : SIM_CALIBRATE_EINVAL;
        goto done;
    }
    double ss;
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &ss);
    rep->initial_cost = 0.5 * ss;
    int info = 0;
    gs = gsl_multifit_nlinear_driver(opts->max_iter, opts->xtol, opts->gtol, opts->ftol, NULL,
                                     NULL, &info, w);
    rep->iterations = gsl_multifit_nlinear_niter(w);
    rep->nfev = fdf.nevalf;
    rep->solver_info = info;
    if (c->sim_simulate_status && gs == GSL_EBADFUNC) {
        rc = SIM_CALIBRATE_ESIM;
        goto done;
    }
    /* The workspace's position, residual and Jacobian belong to the last accepted
     * iterate; refresh the residual there (a rejected trial step may have left the
     * candidate constants elsewhere). */
    const gsl_vector *xf = gsl_multifit_nlinear_position(w);
    gsl_vector *f = gsl_multifit_nlinear_residual(w);
    if (resid(xf, c, f) != GSL_SUCCESS) {
        rc = SIM_CALIBRATE_ESIM;
        goto done;
    }
    gsl_blas_ddot(f, f, &ss);
    /* Unweighted residuals out and in the rms: the weights only shape the fit. */
    double raw_ss = 0;
    for (size_t i = 0; i < nresid; i++) {
        const double raw = gsl_vector_get(f, i) / residual_weight_sqrt(c, i);
        raw_ss += raw * raw;
        if (residuals) residuals[i] = raw;
    }
    rep->cost = 0.5 * ss;
    rep->rms = sqrt(raw_ss / (double)nuse);
    rep->sigma = sqrt(ss / (double)rep->dof);
    const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    const int cs = gsl_multifit_nlinear_covar(J, 0.0, cov);
    for (size_t j = 0; j < np; j++) {
        const sim_calibrate_param *p = &c->params[j];
        const double u = gsl_vector_get(xf, j);
        rep->value[j] = to_p(p, u);
        const double span = p->upper - p->lower;
        rep->at_bound[j] =
            rep->value[j] - p->lower < 1e-6 * span || p->upper - rep->value[j] < 1e-6 * span;
        for (size_t i = 0; i < np; i++) {
            const double cu = cs ? NAN : gsl_matrix_get(cov, j, i);
            rep->covar[j * np + i] =
                ss / (double)rep->dof * dp_du(p, u) * dp_du(&c->params[i], gsl_vector_get(xf, i)) * cu;
        }
        rep->se[j] = sqrt(rep->covar[j * np + j]);
    }
    if (gs != GSL_SUCCESS) {
        rc = SIM_CALIBRATE_ENOCONV;
        goto done;
    }
    rep->converged = 1;
    if (fitted) *fitted = c->work;
    if (fitted_switches && c->nsw) memcpy(fitted_switches, c->sw, c->nsw * sizeof *c->sw);
done:
    gsl_multifit_nlinear_free(w);
    gsl_vector_free(x);
    gsl_matrix_free(cov);
    return rc;
}

static void report_init(sim_calibrate_report *rep, const sim_calibrate_opts *opts)
{
    memset(rep, 0, sizeof *rep);
    for (size_t j = 0; j < SIM_CALIBRATE_MAX_PARAMS; j++) rep->value[j] = rep->se[j] = NAN;
    rep->cost = rep->initial_cost = rep->rms = rep->sigma = NAN;
    if (opts) rep->opts = *opts;
}

int sim_calibrate_fit_motion(const dyn_model *m, const sim_simulate_config *cfg, const double *t, size_t nframe,
                   const double *q_meas, const sim_calibrate_param *params, size_t nparam,
                   const double *weights, const sim_calibrate_opts *opts, sim_calibrate_report *rep,
                   dyn_model *fitted, sim_simulate_switch *fitted_switches, double *residuals)
{
    if (!m || !cfg || !cfg->free_mask || !t || !q_meas || !opts || !rep) return SIM_CALIBRATE_EINVAL;
    report_init(rep, opts);
    if (!check_opts(opts)) return SIM_CALIBRATE_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return SIM_CALIBRATE_EINVAL;
    if (cfg->nswitch > SIM_SIMULATE_MAX_SWITCHES || (cfg->nswitch && !cfg->switches)) return SIM_CALIBRATE_EPARAM;
    int rc = check_params(m, cfg->switches, cfg->nswitch, params, nparam);
    if (rc) return rc;
    if (weights)
        for (size_t k = 0; k < m->ncoord; k++)
            if (cfg->free_mask[k] && (!isfinite(weights[k]) || !(weights[k] > 0)))
                return SIM_CALIBRATE_EINVAL;
    sim_calibrate_ctx *c = calloc(1, sizeof *c);
    if (!c) return SIM_CALIBRATE_ENOMEM;
    c->mode = MODE_MOTION;
    c->weights = weights;
    c->work = *m;
    c->nsw = cfg->nswitch;
    if (c->nsw) memcpy(c->sw, cfg->switches, c->nsw * sizeof *c->sw);
    c->params = params;
    c->np = nparam;
    c->cfg = *cfg;
    c->cfg.switches = c->sw;
    c->t = t;
    c->q_meas = q_meas;
    c->nframe = nframe;
    size_t nfree = 0;
    for (size_t k = 0; k < m->ncoord; k++) nfree += cfg->free_mask[k] != 0;
    /* A first simulation with the initial values finds a bad configuration before the
     * solver (whose failure would otherwise read as a failed candidate). */
    c->q_sim = nframe ? malloc(nframe * m->ncoord * sizeof *c->q_sim) : NULL;
    if (!c->q_sim) {
        free(c);
        return nframe ? SIM_CALIBRATE_ENOMEM : SIM_CALIBRATE_EINVAL;
    }
    gsl_vector *x0 = gsl_vector_alloc(nparam);
    if (!x0) {
        free(c->q_sim);
        free(c);
        return SIM_CALIBRATE_ENOMEM;
    }
    for (size_t j = 0; j < nparam; j++) gsl_vector_set(x0, j, to_u(&params[j], params[j].initial));
    set_params(c, x0);
    gsl_vector_free(x0);
    sim_simulate_report srep;
    rc = sim_simulate_run(&c->work, &c->cfg, t, nframe, q_meas, c->q_sim, NULL, &srep);
    if (rc) {
        rep->sim_simulate_status = rc;
        rc = SIM_CALIBRATE_ESIM;
    } else {
        const size_t nres = (nframe - 1) * nfree;
        rc = solve(c, nres, nres, opts, rep, fitted, fitted_switches, residuals);
        rep->sim_simulate_status = c->sim_simulate_status;
    }
    free(c->q_sim);
    free(c);
    return rc;
}

int sim_calibrate_fit_moments(const dyn_model *m, const double *q, const double *qdot, size_t nframe,
                    const sim_calibrate_target *targets, size_t ntarget, const double *target_values,
                    const sim_simulate_switch *switches, size_t nswitch, const sim_calibrate_param *params,
                    size_t nparam, const double *weights, const sim_calibrate_opts *opts,
                    sim_calibrate_report *rep, dyn_model *fitted, sim_simulate_switch *fitted_switches,
                    double *residuals)
{
    if (!m || !q || !qdot || !targets || !target_values || !opts || !rep || !nframe || !ntarget)
        return SIM_CALIBRATE_EINVAL;
    report_init(rep, opts);
    if (!check_opts(opts)) return SIM_CALIBRATE_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return SIM_CALIBRATE_EINVAL;
    if (nswitch > SIM_SIMULATE_MAX_SWITCHES || (nswitch && !switches)) return SIM_CALIBRATE_EPARAM;
    for (size_t s = 0; s < nswitch; s++)
        if (switches[s].muscle >= m->nmuscle || switches[s].coord >= m->ncoord ||
            !isfinite(switches[s].threshold) || dyn_muscle_check(&switches[s].law))
            return SIM_CALIBRATE_EPARAM;
    for (size_t j = 0; j < ntarget; j++)
        if (targets[j].muscle >= m->nmuscle || targets[j].coord >= m->ncoord) return SIM_CALIBRATE_ETARGET;
    int rc = check_params(m, switches, nswitch, params, nparam);
    if (rc) return rc;
    const size_t n = m->ncoord, nm = m->nmuscle;
    for (size_t i = 0; i < nframe * n; i++)
        if (!isfinite(q[i]) || !isfinite(qdot[i])) return SIM_CALIBRATE_EINVAL;
    for (size_t i = 0; i < nframe * ntarget; i++)
        if (isinf(target_values[i])) return SIM_CALIBRATE_EINVAL;
    if (weights)
        for (size_t j = 0; j < ntarget; j++)
            if (!isfinite(weights[j]) || !(weights[j] > 0)) return SIM_CALIBRATE_EINVAL;

    sim_calibrate_ctx *c = calloc(1, sizeof *c);
    if (!c) return SIM_CALIBRATE_ENOMEM;
    c->mode = MODE_MOMENTS;
    c->weights = weights;
    c->work = *m;
    c->nsw = nswitch;
    if (nswitch) memcpy(c->sw, switches, nswitch * sizeof *c->sw);
    c->params = params;
    c->np = nparam;
    c->nframe = nframe;
    c->targets = targets;
    c->ntarget = ntarget;
    c->target_values = target_values;
    c->len = malloc(nframe * (nm ? nm : 1) * sizeof *c->len);
    c->vel = malloc(nframe * (nm ? nm : 1) * sizeof *c->vel);
    c->arm = malloc(nframe * ntarget * sizeof *c->arm);
    c->law_of = malloc(nframe * (nm ? nm : 1) * sizeof *c->law_of);
    if (!c->len || !c->vel || !c->arm || !c->law_of) {
        rc = SIM_CALIBRATE_ENOMEM;
        goto out;
    }
    /* Geometry does not depend on the constants: one inverse-dynamics pass. */
    size_t since[SIM_SIMULATE_MAX_SWITCHES];
    for (size_t s = 0; s < nswitch; s++) since[s] = SIZE_MAX;
    double zero[DYN_MODEL_MAX_COORDS] = {0};
    for (size_t i = 0; i < nframe; i++) {
        dyn_lagrange_result r;
        if (dyn_lagrange_inverse(m, q + i * n, qdot + i * n, zero, &r)) {
            rc = SIM_CALIBRATE_EINVAL;
            goto out;
        }
        for (size_t mu = 0; mu < nm; mu++) {
            c->len[i * nm + mu] = r.length[mu];
            c->vel[i * nm + mu] = r.velocity[mu];
        }
        for (size_t j = 0; j < ntarget; j++)
            c->arm[i * ntarget + j] = r.moment_arm[targets[j].muscle][targets[j].coord];
        for (size_t s = 0; s < nswitch; s++) {
            const double v = q[i * n + switches[s].coord];
            const int holds = switches[s].rising ? v >= switches[s].threshold
                                                 : v <= switches[s].threshold;
            if (since[s] == SIZE_MAX && holds) since[s] = i;
        }
        /* The switch that fired last rules its muscle; at the same frame the later one. */
        for (size_t mu = 0; mu < nm; mu++) {
            int best = -1;
            for (size_t s = 0; s < nswitch; s++)
                if (switches[s].muscle == mu && since[s] != SIZE_MAX &&
                    (best < 0 || since[s] >= since[best]))
                    best = (int)s;
            c->law_of[i * nm + mu] = best;
        }
    }
    size_t nuse = 0;
    for (size_t i = 0; i < nframe * ntarget; i++) nuse += isfinite(target_values[i]) != 0;
    rc = solve(c, nframe * ntarget, nuse, opts, rep, fitted, fitted_switches, residuals);
out:
    free(c->len);
    free(c->vel);
    free(c->arm);
    free(c->law_of);
    free(c);
    return rc;
}
