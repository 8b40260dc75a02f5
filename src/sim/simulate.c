/* simulate.c - forward simulation over a measured time base with prescribed coordinates,
 * a hand-held load and phase-switched muscle constants (MODEL.md 8).  See simulate.h. */
#include "sim/simulate.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static const char *const sim_messages[SIM_SIMULATE_NSTATUS] = {
    [SIM_SIMULATE_OK] = "success",
    [SIM_SIMULATE_EINVAL] = "simulate: NULL pointer, non-finite number or bad option",
    [SIM_SIMULATE_ENOMEM] = "simulate: out of memory",
    [SIM_SIMULATE_EMODEL] = "simulate: invalid model or dynamics not computable",
    [SIM_SIMULATE_ECONFLICT] = "simulate: a coordinate is both free and locked",
    [SIM_SIMULATE_ENOFREE] = "simulate: no free coordinate",
    [SIM_SIMULATE_EMASS] = "simulate: load mass negative or not finite",
    [SIM_SIMULATE_ELOAD] = "simulate: load body missing or not a point body",
    [SIM_SIMULATE_ETIME] = "simulate: fewer than 3 frames or times not strictly increasing",
    [SIM_SIMULATE_ESWITCH] = "simulate: phase switch names a missing muscle or coordinate or an "
                    "invalid law",
    [SIM_SIMULATE_ESINGULAR] = "simulate: mass matrix of the free coordinates not positive definite",
    [SIM_SIMULATE_EDIVERGE] = "simulate: integration diverged (step size underflow, step limit or "
                     "speed limit)",
};

const char *sim_simulate_strerror(int status)
{
    if (status < 0 || status >= SIM_SIMULATE_NSTATUS) return "simulate: unknown status";
    return sim_messages[status];
}

/* Splines of the prescribed coordinates; the accelerators are the only mutable state and
 * belong to one run. */
typedef struct {
    size_t n, nframe;
    double t0, t1;
    unsigned char prescribed[DYN_MODEL_MAX_COORDS];
    gsl_spline *spline[DYN_MODEL_MAX_COORDS];
    gsl_interp_accel *acc[DYN_MODEL_MAX_COORDS];
} sim_simulate_ctx;

static int prescribe(void *vctx, double t, double *q, double *qdot, double *qddot)
{
    sim_simulate_ctx *c = vctx;
    /* The driver never asks beyond the frame interval, but rounding may put t an ulp
     * outside the data range, where GSL refuses to evaluate. */
    const double tc = t < c->t0 ? c->t0 : (t > c->t1 ? c->t1 : t);
    for (size_t k = 0; k < c->n; k++) {
        if (!c->prescribed[k]) continue;
        if (gsl_spline_eval_e(c->spline[k], tc, c->acc[k], &q[k]) ||
            gsl_spline_eval_deriv_e(c->spline[k], tc, c->acc[k], &qdot[k]) ||
            gsl_spline_eval_deriv2_e(c->spline[k], tc, c->acc[k], &qddot[k]))
            return 1;
    }
    return 0;
}

static void ctx_free(sim_simulate_ctx *c)
{
    for (size_t k = 0; k < DYN_MODEL_MAX_COORDS; k++) {
        if (c->spline[k]) gsl_spline_free(c->spline[k]);
        if (c->acc[k]) gsl_interp_accel_free(c->acc[k]);
    }
}

static int map_forward(int rc)
{
    switch (rc) {
    case DYN_FORWARD_OK: return SIM_SIMULATE_OK;
    case DYN_FORWARD_ENOMEM: return SIM_SIMULATE_ENOMEM;
    case DYN_FORWARD_ESINGULAR: return SIM_SIMULATE_ESINGULAR;
    case DYN_FORWARD_ESTEP: return SIM_SIMULATE_EDIVERGE;
    case DYN_FORWARD_EMODEL: return SIM_SIMULATE_EMODEL;
    case DYN_FORWARD_ENOFREE: return SIM_SIMULATE_ENOFREE;
    default: return SIM_SIMULATE_EINVAL;
    }
}

static int switch_holds(const sim_simulate_switch *s, const double *q)
{
    return s->rising ? q[s->coord] >= s->threshold : q[s->coord] <= s->threshold;
}

/* >= 0 exactly when the switch's condition holds. */
static double switch_margin(const sim_simulate_switch *s, const double *q)
{
    return s->rising ? q[s->coord] - s->threshold : s->threshold - q[s->coord];
}

int sim_simulate_agreement(const double *a, const double *b, size_t n, size_t stride, double *r,
                  double *rms)
{
    if (!a || !b || !r || !rms || stride == 0) return SIM_SIMULATE_EINVAL;
    double ma = 0, mb = 0, ss = 0;
    size_t cnt = 0;
    for (size_t i = 0; i < n; i++) {
        const double x = a[i * stride], y = b[i * stride];
        if (!isfinite(x) || !isfinite(y)) continue;
        cnt++;
        ma += x;
        mb += y;
        ss += (x - y) * (x - y);
    }
    *rms = cnt ? sqrt(ss / (double)cnt) : NAN;
    *r = NAN;
    if (cnt < 2) return SIM_SIMULATE_OK;
    ma /= (double)cnt;
    mb /= (double)cnt;
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < n; i++) {
        const double x = a[i * stride], y = b[i * stride];
        if (!isfinite(x) || !isfinite(y)) continue;
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if (saa > 0 && sbb > 0) *r = sab / sqrt(saa * sbb);
    return SIM_SIMULATE_OK;
}

/* Everything sim_simulate_run checks before integrating. */
static int check_config(const dyn_model *m, const sim_simulate_config *cfg, const double *t,
                        size_t nframe, const double *q_meas)
{
    if (dyn_model_check(m) != DYN_MODEL_OK) return SIM_SIMULATE_EMODEL;
    const size_t n = m->ncoord;
    size_t nfree = 0;
    for (size_t k = 0; k < n; k++) {
        if (cfg->free_mask[k]) nfree++;
        if (cfg->free_mask[k] && cfg->locked_mask && cfg->locked_mask[k]) return SIM_SIMULATE_ECONFLICT;
    }
    if (!nfree) return SIM_SIMULATE_ENOFREE;
    if (!isfinite(cfg->load_mass) || cfg->load_mass < 0) return SIM_SIMULATE_EMASS;
    if (cfg->load_body >= 0) {
        if ((size_t)cfg->load_body >= m->nbody) return SIM_SIMULATE_ELOAD;
        const dyn_model_body *b = &m->body[cfg->load_body];
        for (int k = 0; k < 3; k++)
            if (b->com[k] != 0.0 || b->inertia[k] != 0.0) return SIM_SIMULATE_ELOAD;
    } else if (cfg->load_body != -1 || cfg->load_mass != 0.0) {
        return SIM_SIMULATE_ELOAD;
    }
    if (nframe < 3) return SIM_SIMULATE_ETIME;
    for (size_t i = 0; i < nframe; i++) {
        if (!isfinite(t[i])) return SIM_SIMULATE_EINVAL;
        if (i && !(t[i] > t[i - 1])) return SIM_SIMULATE_ETIME;
        for (size_t k = 0; k < n; k++)
            if (!isfinite(q_meas[i * n + k])) return SIM_SIMULATE_EINVAL;
    }
    for (size_t k = 0; k < n; k++)
        if ((cfg->q0 && !isfinite(cfg->q0[k])) || (cfg->qdot0 && !isfinite(cfg->qdot0[k])))
            return SIM_SIMULATE_EINVAL;
    if (cfg->nswitch > SIM_SIMULATE_MAX_SWITCHES || (cfg->nswitch && !cfg->switches)) return SIM_SIMULATE_ESWITCH;
    for (size_t s = 0; s < cfg->nswitch; s++) {
        const sim_simulate_switch *sw = &cfg->switches[s];
        if (sw->muscle >= m->nmuscle || sw->coord >= n || !isfinite(sw->threshold) ||
            dyn_muscle_check(&sw->law) != DYN_MUSCLE_OK)
            return SIM_SIMULATE_ESWITCH;
    }
    if (!(cfg->switch_tol > 0) || !isfinite(cfg->switch_tol) || !(cfg->max_speed >= 0) ||
        !isfinite(cfg->max_speed))
        return SIM_SIMULATE_EINVAL;
    return SIM_SIMULATE_OK;
}

typedef struct {
    dyn_forward *f;
    const sim_simulate_config *cfg;
    size_t n;
    unsigned char latched[SIM_SIMULATE_MAX_SWITCHES];
} sim_simulate_run_state;

/* Speeds of the free coordinates within the limit. */
static int speed_ok(const sim_simulate_run_state *s, const double *q, const double *qd)
{
    for (size_t k = 0; k < s->n; k++) {
        if (!isfinite(q[k]) || !isfinite(qd[k])) return 0;
        if (s->cfg->free_mask[k] && s->cfg->max_speed > 0 && fabs(qd[k]) > s->cfg->max_speed)
            return 0;
    }
    return 1;
}

/* From (ta, qa, qda) with the integrator positioned there, integrates to tb; fires the
 * switches whose condition becomes true on the way, in time order, at their located
 * times.  On return the integrator and (qb, qdb) are at tb. */
static int advance_interval(sim_simulate_run_state *s, double ta, const double *qa, const double *qda,
                            double tb, double *qb, double *qdb, sim_simulate_report *rep)
{
    const size_t n = s->n;
    double q0[DYN_MODEL_MAX_COORDS], qd0[DYN_MODEL_MAX_COORDS];
    memcpy(q0, qa, n * sizeof *q0);
    memcpy(qd0, qda, n * sizeof *qd0);
    for (;;) {
        int rc = dyn_forward_advance(s->f, tb, qb, qdb);
        if (rc) {
            rep->forward_status = rc;
            return map_forward(rc);
        }
        if (!speed_ok(s, qb, qdb)) return SIM_SIMULATE_EDIVERGE;
        size_t first = SIZE_MAX;
        double tfirst = tb;
        double qf[DYN_MODEL_MAX_COORDS], qdf[DYN_MODEL_MAX_COORDS];
        for (size_t w = 0; w < s->cfg->nswitch; w++) {
            const sim_simulate_switch *sw = &s->cfg->switches[w];
            if (s->latched[w] || !switch_holds(sw, qb)) continue;
            /* A switch with the same condition as one already located fires with it
             * (below): one search serves both, as for the biceps-triceps pair. */
            int same = 0;
            for (size_t v = 0; v < w && !same; v++) {
                const sim_simulate_switch *o = &s->cfg->switches[v];
                same = !s->latched[v] && o->coord == sw->coord &&
                       o->threshold == sw->threshold && !o->rising == !sw->rising;
            }
            if (same) continue;
            /* Bracket [lo, hi]: the condition is false at lo and true at hi.  It is
             * narrowed by regula falsi with the Illinois modification on
             * g = +-(q - threshold) (superlinear, a few integrations), kept at least
             * tol/2 inside the bracket so the bracket itself shrinks below tol, with a
             * bisection step whenever three steps in a row failed to halve it. */
            double lo = ta, hi = tb;
            double glo = switch_margin(sw, q0), ghi = switch_margin(sw, qb);
            double qlo[DYN_MODEL_MAX_COORDS], qdlo[DYN_MODEL_MAX_COORDS];
            double qhi[DYN_MODEL_MAX_COORDS], qdhi[DYN_MODEL_MAX_COORDS];
            memcpy(qlo, q0, n * sizeof *qlo);
            memcpy(qdlo, qd0, n * sizeof *qdlo);
            memcpy(qhi, qb, n * sizeof *qhi);
            memcpy(qdhi, qdb, n * sizeof *qdhi);
            int kept = 0, slow = 0;
            while (hi - lo > s->cfg->switch_tol) {
                const double width = hi - lo, m = 0.5 * s->cfg->switch_tol;
                double tm = 0.5 * (lo + hi);
                if (slow < 3 && ghi - glo > 0) tm = hi - ghi * width / (ghi - glo);
                if (!(tm > lo + m)) tm = lo + m;
                if (!(tm < hi - m)) tm = hi - m;
                if (!(tm > lo && tm < hi)) break;
                double qm[DYN_MODEL_MAX_COORDS], qdm[DYN_MODEL_MAX_COORDS];
                rc = dyn_forward_reset(s->f, lo, qlo, qdlo);
                if (!rc) rc = dyn_forward_advance(s->f, tm, qm, qdm);
                if (rc) {
                    rep->forward_status = rc;
                    return map_forward(rc);
                }
                if (switch_holds(sw, qm)) {
                    hi = tm;
                    ghi = switch_margin(sw, qm);
                    memcpy(qhi, qm, n * sizeof *qhi);
                    memcpy(qdhi, qdm, n * sizeof *qdhi);
                    if (kept == -1) glo *= 0.5; /* lo kept twice: Illinois */
                    kept = -1;
                } else {
                    lo = tm;
                    glo = switch_margin(sw, qm);
                    memcpy(qlo, qm, n * sizeof *qlo);
                    memcpy(qdlo, qdm, n * sizeof *qdlo);
                    if (kept == 1) ghi *= 0.5;
                    kept = 1;
                }
                slow = hi - lo > 0.5 * width ? slow + 1 : 0; /* a bisection step resets it */
            }
            if (first == SIZE_MAX || hi < tfirst) {
                first = w;
                tfirst = hi;
                memcpy(qf, qhi, n * sizeof *qf);
                memcpy(qdf, qdhi, n * sizeof *qdf);
            }
        }
        if (first == SIZE_MAX) return SIM_SIMULATE_OK; /* no search ran: the integrator is at tb */
        s->latched[first] = 1;
        rep->switch_time[first] = tfirst;
        dyn_model *own = dyn_forward_model(s->f);
        own->muscle[s->cfg->switches[first].muscle].law = s->cfg->switches[first].law;
        /* Other switches whose condition already holds at the same instant fire too. */
        for (size_t w = 0; w < s->cfg->nswitch; w++) {
            const sim_simulate_switch *sw = &s->cfg->switches[w];
            if (!s->latched[w] && switch_holds(sw, qf)) {
                s->latched[w] = 1;
                rep->switch_time[w] = tfirst;
                own->muscle[sw->muscle].law = sw->law;
            }
        }
        rc = dyn_forward_reset(s->f, tfirst, qf, qdf);
        if (rc) return map_forward(rc);
        if (!(tb > tfirst)) {
            memcpy(qb, qf, n * sizeof *qb);
            memcpy(qdb, qdf, n * sizeof *qdb);
            return SIM_SIMULATE_OK;
        }
        ta = tfirst;
        memcpy(q0, qf, n * sizeof *q0);
        memcpy(qd0, qdf, n * sizeof *qd0);
    }
}

int sim_simulate_run(const dyn_model *m, const sim_simulate_config *cfg, const double *t, size_t nframe,
            const double *q_meas, double *q_sim, double *qdot_sim, sim_simulate_report *rep)
{
    if (!m || !cfg || !cfg->free_mask || !t || !q_meas || !q_sim || !rep) return SIM_SIMULATE_EINVAL;
    memset(rep, 0, sizeof *rep);
    for (size_t k = 0; k < DYN_MODEL_MAX_COORDS; k++) rep->pearson_r[k] = rep->rms[k] = NAN;
    for (size_t w = 0; w < SIM_SIMULATE_MAX_SWITCHES; w++) rep->switch_time[w] = NAN;
    rep->ode = cfg->ode;
    rep->switch_tol = cfg->switch_tol;
    int rc = check_config(m, cfg, t, nframe, q_meas);
    if (rc) return rc;
    const size_t n = m->ncoord;
    rep->ncoord = n;
    rep->nframe = nframe;

    dyn_model local = *m;
    if (cfg->load_body >= 0) local.body[cfg->load_body].mass = cfg->load_mass;

    sim_simulate_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    ctx.n = n;
    ctx.nframe = nframe;
    ctx.t0 = t[0];
    ctx.t1 = t[nframe - 1];
    double *col = malloc(nframe * sizeof *col);
    if (!col) return SIM_SIMULATE_ENOMEM;
    int any_prescribed = 0;
    rc = SIM_SIMULATE_OK;
    for (size_t k = 0; k < n && !rc; k++) {
        const int locked = cfg->locked_mask && cfg->locked_mask[k];
        ctx.prescribed[k] = !cfg->free_mask[k] && !locked;
        /* Free coordinates need a spline only for their initial slope. */
        if (!ctx.prescribed[k] && !(cfg->free_mask[k] && !cfg->qdot0)) continue;
        any_prescribed |= ctx.prescribed[k];
        ctx.spline[k] = gsl_spline_alloc(gsl_interp_cspline, nframe);
        ctx.acc[k] = gsl_interp_accel_alloc();
        if (!ctx.spline[k] || !ctx.acc[k]) {
            rc = SIM_SIMULATE_ENOMEM;
            break;
        }
        for (size_t i = 0; i < nframe; i++) col[i] = q_meas[i * n + k];
        if (gsl_spline_init(ctx.spline[k], t, col, nframe)) rc = SIM_SIMULATE_EINVAL;
    }
    free(col);

    double q[DYN_MODEL_MAX_COORDS], qd[DYN_MODEL_MAX_COORDS], qdd[DYN_MODEL_MAX_COORDS];
    for (size_t k = 0; k < n && !rc; k++) {
        q[k] = cfg->q0 ? cfg->q0[k] : q_meas[k];
        if (cfg->qdot0)
            qd[k] = cfg->qdot0[k];
        else if (ctx.spline[k])
            rc = gsl_spline_eval_deriv_e(ctx.spline[k], t[0], ctx.acc[k], &qd[k]) ? SIM_SIMULATE_EINVAL
                                                                                 : SIM_SIMULATE_OK;
        else
            qd[k] = 0.0; /* locked */
    }
    for (size_t k = 0; k < n && !rc; k++) {
        const int locked = cfg->locked_mask && cfg->locked_mask[k];
        if (locked) qd[k] = 0.0;
    }
    if (!rc && any_prescribed && prescribe(&ctx, t[0], q, qd, qdd)) rc = SIM_SIMULATE_EINVAL;

    sim_simulate_run_state st;
    memset(&st, 0, sizeof st);
    st.cfg = cfg;
    st.n = n;
    if (!rc) {
        int frc = dyn_forward_alloc(&local, cfg->free_mask, &cfg->ode, &st.f);
        if (frc) {
            rep->forward_status = frc;
            rc = map_forward(frc);
        }
    }
    if (!rc) {
        dyn_forward_set_callbacks(st.f, any_prescribed ? prescribe : NULL, NULL, &ctx);
        int frc = dyn_forward_reset(st.f, t[0], q, qd);
        if (frc) rc = map_forward(frc);
    }
    /* Switches whose condition holds at the start fire there. */
    if (!rc) {
        dyn_model *own = dyn_forward_model(st.f);
        for (size_t w = 0; w < cfg->nswitch; w++)
            if (switch_holds(&cfg->switches[w], q)) {
                st.latched[w] = 1;
                rep->switch_time[w] = t[0];
                own->muscle[cfg->switches[w].muscle].law = cfg->switches[w].law;
            }
        memcpy(q_sim, q, n * sizeof *q);
        if (qdot_sim) memcpy(qdot_sim, qd, n * sizeof *qd);
        rep->nframe_done = 1;
    }
    for (size_t i = 1; i < nframe && !rc; i++) {
        double qb[DYN_MODEL_MAX_COORDS], qdb[DYN_MODEL_MAX_COORDS];
        rc = advance_interval(&st, t[i - 1], q, qd, t[i], qb, qdb, rep);
        if (rc) break;
        memcpy(q, qb, n * sizeof *q);
        memcpy(qd, qdb, n * sizeof *qd);
        memcpy(q_sim + i * n, q, n * sizeof *q);
        if (qdot_sim) memcpy(qdot_sim + i * n, qd, n * sizeof *qd);
        rep->nframe_done = i + 1;
    }
    dyn_forward_free(st.f);
    ctx_free(&ctx);
    if (rc) return rc;
    for (size_t k = 0; k < n; k++) {
        if (!cfg->free_mask[k]) continue;
        if (sim_simulate_agreement(q_sim + k, q_meas + k, nframe, n, &rep->pearson_r[k], &rep->rms[k]))
            return SIM_SIMULATE_EINVAL;
    }
    return SIM_SIMULATE_OK;
}
