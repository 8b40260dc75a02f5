/* calibrate.h - fitting muscle constants by bounded nonlinear least squares (MODEL.md 8:
 * "calibration replaces visual tuning"; the dissertation's 5.1.1 tuned them by eye).
 *
 * Each fitted parameter is one constant (K1, K2 or mu) of one muscle element, either of
 * its base law (the model's) or of the law a phase switch (simulate.h) puts in place.  Two
 * sources of residuals:
 * - motion: the simulator (sim_run) with the candidate constants, residuals simulated
 *   minus measured angle of every free coordinate at every frame after the first;
 * - moments: given target generalized forces of chosen (muscle, coordinate) pairs per frame
 *   (e.g. EMG-based, emg.h), residuals model minus target, where the model's muscle moment
 *   is Q_m = -(K1 (l - E1) + K2 (l - E2) + alpha(ldot) mu ldot) dl/dq (lagrange.h) at the
 *   frame's measured state.  A switch is in force from the first frame at which its
 *   condition holds (frame resolution, no bisection: there is no integration here).
 *   Targets that are NaN contribute a zero residual and no degree of freedom.
 *
 * Weights (optional, per free coordinate or per target) multiply the squared residuals;
 * they are relative: the standard errors are scaled by the weighted residual variance
 * (below), so only their ratios matter.  The reported residuals and rms are unweighted.
 *
 * Bounds by a smooth transform: the solver works on u with
 *     p = lower + (upper - lower) / (1 + exp(-u)),
 * so every iterate lies strictly inside (lower, upper) and the problem is unconstrained
 * for GSL's trust-region solver (gsl_multifit_nlinear, Levenberg-Marquardt with geodesic
 * acceleration, Jacobian by central differences in u).  Standard errors: with J the
 * Jacobian at the optimum in u, D = diag(dp/du), W the weights,
 *     s^2 = sum w r^2 / (n - p),   cov(p) = s^2 D (J^T W J)^-1 D.
 * A parameter within 1e-6 of its range from a bound is flagged `at_bound`: there the
 * transform flattens, its standard error means little and the bound, not the data,
 * decided the value.
 *
 * A fit that does not converge (iteration limit, no progress) returns CAL_ENOCONV: the
 * report then holds the last iterate for diagnosis, and the fitted model and switches are
 * not written.  No state; never prints.  GSL's default error handler aborts: the program
 * installs its own. */
#ifndef PITCHLAB_SIM_CALIBRATE_H
#define PITCHLAB_SIM_CALIBRATE_H

#include <stddef.h>

#include "dyn/model.h"
#include "sim/simulate.h"

#define CAL_MAX_PARAMS 16

typedef enum {
    CAL_OK = 0,
    CAL_EINVAL,   /* NULL pointer, non-finite input, bad option */
    CAL_ENOMEM,
    CAL_EPARAM,   /* a parameter names a missing muscle, field or switch, or repeats one */
    CAL_EBOUNDS,  /* lower >= upper, a bound not finite or negative, initial not inside */
    CAL_EDOF,     /* fewer usable residuals than parameters */
    CAL_ETARGET,  /* a target names a missing muscle or coordinate */
    CAL_ESIM,     /* the simulation (or the model's evaluation) failed; see sim_status */
    CAL_ENOCONV,  /* the solver stopped without meeting its tests */
    CAL_NSTATUS
} cal_status;

typedef enum { CAL_K1 = 0, CAL_K2, CAL_MU } cal_field;

typedef struct {
    size_t muscle;       /* muscle index in the model */
    int field;           /* cal_field */
    int phase;           /* -1: the base law; s >= 0: the law of switch s */
    double lower, upper; /* 0 <= lower < upper, finite */
    double initial;      /* lower < initial < upper */
} cal_param;

typedef struct {
    size_t max_iter;     /* solver iterations (> 0) */
    double xtol, gtol, ftol; /* GSL's tests (gsl_multifit_nlinear_test), > 0 */
    double fd_step;      /* central-difference step in u (> 0, e.g. 1e-5) */
} cal_opts;

typedef struct {
    size_t nparam, nresid, dof;       /* dof = usable residuals - parameters */
    double value[CAL_MAX_PARAMS];     /* fitted (or last) constants */
    double se[CAL_MAX_PARAMS];        /* standard errors */
    int at_bound[CAL_MAX_PARAMS];
    double covar[CAL_MAX_PARAMS * CAL_MAX_PARAMS]; /* nparam x nparam, row-major */
    double initial_cost, cost;        /* 1/2 sum r^2 at the start and the end */
    double rms;                       /* sqrt(sum r^2 / usable residuals), unweighted */
    double sigma;                     /* s above (weighted) */
    size_t iterations, nfev;
    int converged;                    /* 1 only with CAL_OK */
    int solver_info;                  /* GSL's info: 1 step small, 2 gradient small */
    int sim_status;                   /* sim_run's status behind CAL_ESIM, else 0 */
    cal_opts opts;                    /* the tolerances used */
} cal_report;

/* Message for a status code; never NULL. */
const char *cal_strerror(int status);

/* A target of the moments fit: muscle `muscle`'s generalized force on coordinate `coord`. */
typedef struct {
    size_t muscle, coord;
} cal_target;

/* Fits params to measured motion through sim_run(m, cfg, t, nframe, q_meas) (simulate.h:
 * cfg's switches carry the phase laws).  weights (may be NULL = all 1): m->ncoord entries,
 * > 0 for every free coordinate, multiplying that coordinate's squared residuals (e.g.
 * 1 / variance, to mix angles and translations).  On success writes the model with fitted base
 * laws to *fitted and the switches with fitted laws to fitted_switches (cfg->nswitch
 * entries), either may be NULL.  residuals (may be NULL; caller-owned, (nframe - 1) x
 * nfree entries, frame-major, free coordinates ascending) receives simulated minus
 * measured at the fitted values, or at the last iterate with CAL_ENOCONV.  Every residual
 * evaluation runs one simulation. */
__attribute__((warn_unused_result))
int cal_fit_motion(const dyn_model *m, const sim_config *cfg, const double *t, size_t nframe,
                   const double *q_meas, const cal_param *params, size_t nparam,
                   const double *weights, const cal_opts *opts, cal_report *rep,
                   dyn_model *fitted, sim_switch *fitted_switches, double *residuals);

/* Fits params to target muscle moments: q and qdot are nframe x m->ncoord measured states,
 * targets name ntarget (muscle, coordinate) pairs, target_values is nframe x ntarget
 * (N m; NaN = missing), weights (ntarget entries > 0, or NULL = all 1) weigh each target's
 * squared residuals (e.g. 1 / its noise variance when the targets' noise levels differ).
 * switches (nswitch, may be NULL when 0) carry the phase laws.
 * Outputs as cal_fit_motion; residuals has nframe x ntarget entries (model minus target,
 * 0 where the target is missing). */
__attribute__((warn_unused_result))
int cal_fit_moments(const dyn_model *m, const double *q, const double *qdot, size_t nframe,
                    const cal_target *targets, size_t ntarget, const double *target_values,
                    const sim_switch *switches, size_t nswitch, const cal_param *params,
                    size_t nparam, const double *weights, const cal_opts *opts,
                    cal_report *rep, dyn_model *fitted, sim_switch *fitted_switches,
                    double *residuals);

#endif
