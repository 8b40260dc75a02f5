/* calibrate.h - fitting muscle constants by bounded nonlinear least squares (MODEL.md 8:
 * "calibration replaces visual tuning"; the dissertation's 5.1.1 tuned them by eye).
 *
 * Each fitted parameter is one constant (K1, K2 or mu) of one muscle element, either of
 * its base law (the model's) or of the law a phase switch (simulate.h) puts in place.  Two
 * sources of residuals:
 * - motion: the simulator (sim_simulate_run) with the candidate constants, residuals simulated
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
 * A fit that does not converge (iteration limit, no progress) returns SIM_CALIBRATE_ENOCONV: the
 * report then holds the last iterate for diagnosis, and the fitted model and switches are
 * not written.  No state; never prints.  GSL's default error handler aborts: the program
 * installs its own. */
#ifndef PITCHLAB_SIM_CALIBRATE_H
#define PITCHLAB_SIM_CALIBRATE_H

#include <stddef.h>

#include "dyn/model.h"
#include "sim/simulate.h"

#define SIM_CALIBRATE_MAX_PARAMS 16

typedef enum {
    SIM_CALIBRATE_OK = 0,
    SIM_CALIBRATE_EINVAL,   /* NULL pointer, non-finite input, bad option */
    SIM_CALIBRATE_ENOMEM,
    SIM_CALIBRATE_EPARAM,   /* a parameter names a missing muscle, field or switch, or repeats one */
    SIM_CALIBRATE_EBOUNDS,  /* lower >= upper, a bound not finite or negative, initial not inside */
    SIM_CALIBRATE_EDOF,     /* fewer usable residuals than parameters */
    SIM_CALIBRATE_ETARGET,  /* a target names a missing muscle or coordinate */
    SIM_CALIBRATE_ESIM,     /* the simulation (or the model's evaluation) failed; see sim_simulate_status */
    SIM_CALIBRATE_ENOCONV,  /* the solver stopped without meeting its tests */
    SIM_CALIBRATE_NSTATUS
} sim_calibrate_status;

typedef enum { SIM_CALIBRATE_K1 = 0, SIM_CALIBRATE_K2, SIM_CALIBRATE_MU } sim_calibrate_field;

typedef struct {
    size_t muscle;       /* muscle index in the model */
    int field;           /* sim_calibrate_field */
    int phase;           /* -1: the base law; s >= 0: the law of switch s */
    double lower, upper; /* 0 <= lower < upper, finite */
    double initial;      /* lower < initial < upper */
} sim_calibrate_param;

typedef struct {
    size_t max_iter;     /* solver iterations (> 0) */
    double xtol, gtol, ftol; /* GSL's tests (gsl_multifit_nlinear_test), > 0 */
    double fd_step;      /* central-difference step in u (> 0, e.g. 1e-5) */
} sim_calibrate_opts;

typedef struct {
    size_t nparam, nresid, dof;       /* dof = usable residuals - parameters */
    double value[SIM_CALIBRATE_MAX_PARAMS];     /* fitted (or last) constants */
    double se[SIM_CALIBRATE_MAX_PARAMS];        /* standard errors */
    int at_bound[SIM_CALIBRATE_MAX_PARAMS];
    double covar[SIM_CALIBRATE_MAX_PARAMS * SIM_CALIBRATE_MAX_PARAMS]; /* nparam x nparam, row-major */
    double initial_cost, cost;        /* 1/2 sum r^2 at the start and the end */
    double rms;                       /* sqrt(sum r^2 / usable residuals), unweighted */
    double sigma;                     /* s above (weighted) */
    size_t iterations, nfev;
    int converged;                    /* 1 only with SIM_CALIBRATE_OK */
    int solver_info;                  /* GSL's info: 1 step small, 2 gradient small */
    int sim_simulate_status;                   /* sim_simulate_run's status behind SIM_CALIBRATE_ESIM, else 0 */
    sim_calibrate_opts opts;                    /* the tolerances used */
} sim_calibrate_report;

/* Message for a status code; never NULL. */
const char *sim_calibrate_strerror(int status);

/* A target of the moments fit: muscle `muscle`'s generalized force on coordinate `coord`. */
typedef struct {
    size_t muscle, coord;
} sim_calibrate_target;

/* Fits params to measured motion through sim_simulate_run(m, cfg, t, nframe, q_meas) (simulate.h:
 * cfg's switches carry the phase laws).  weights (may be NULL = all 1): m->ncoord entries,
 * > 0 for every free coordinate, multiplying that coordinate's squared residuals (e.g.
 * 1 / variance, to mix angles and translations).  On success writes the model with fitted base
 * laws to *fitted and the switches with fitted laws to fitted_switches (cfg->nswitch
 * entries), either may be NULL.  residuals (may be NULL; caller-owned, (nframe - 1) x
 * nfree entries, frame-major, free coordinates ascending) receives simulated minus
 * measured at the fitted values, or at the last iterate with SIM_CALIBRATE_ENOCONV.  Every residual
 * evaluation runs one simulation. */
__attribute__((warn_unused_result))
int sim_calibrate_fit_motion(const dyn_model *m, const sim_simulate_config *cfg, const double *t, size_t nframe,
                   const double *q_meas, const sim_calibrate_param *params, size_t nparam,
                   const double *weights, const sim_calibrate_opts *opts, sim_calibrate_report *rep,
                   dyn_model *fitted, sim_simulate_switch *fitted_switches, double *residuals);

/* Fits params to target muscle moments: q and qdot are nframe x m->ncoord measured states,
 * targets name ntarget (muscle, coordinate) pairs, target_values is nframe x ntarget
 * (N m; NaN = missing), weights (ntarget entries > 0, or NULL = all 1) weigh each target's
 * squared residuals (e.g. 1 / its noise variance when the targets' noise levels differ).
 * switches (nswitch, may be NULL when 0) carry the phase laws.
 * Outputs as sim_calibrate_fit_motion; residuals has nframe x ntarget entries (model minus target,
 * 0 where the target is missing). */
__attribute__((warn_unused_result))
int sim_calibrate_fit_moments(const dyn_model *m, const double *q, const double *qdot, size_t nframe,
                    const sim_calibrate_target *targets, size_t ntarget, const double *target_values,
                    const sim_simulate_switch *switches, size_t nswitch, const sim_calibrate_param *params,
                    size_t nparam, const double *weights, const sim_calibrate_opts *opts,
                    sim_calibrate_report *rep, dyn_model *fitted, sim_simulate_switch *fitted_switches,
                    double *residuals);

#endif
