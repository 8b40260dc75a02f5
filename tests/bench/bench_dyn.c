/* bench_dyn.c - `make bench`, dynamics part (throughput of the dynamics stage).
 *
 * Times the two inverse-dynamics paths of src/dyn on the same frames in one run: a smooth
 * synthetic pitch-like motion of the 13-coordinate arm (every coordinate a sinusoid with
 * its exact derivatives), 600 frames at 240 Hz.  For each path the best of 25 passes (after a warm-up pass)
 * is kept, so a busy shared machine perturbs the figures less.  Prints microseconds per
 * frame of Newton-Euler (ball on), the Lagrangian without and with the five muscle elements,
 * their ratios, the targets (Newton-Euler < 2 us, Lagrangian < 10 us), and the projected
 * time of a 6,300-trial cohort on 2 cores.  Then the joint loads of MODEL.md 4b
 * (src/dyn/loads.h: resolving each frame's Newton-Euler pass into 36 load components and 9
 * powers): their own cost per frame, timed over the same frames' stored Newton-Euler results,
 * and its ratio to the Newton-Euler time.  Exit status 1 when a target is missed.
 *
 * Build: cc -O2 -Isrc tests/bench/bench_dyn.c src/dyn/model.c src/dyn/muscle.c
 *        src/dyn/lagrange.c src/dyn/newton.c src/dyn/loads.c -lm */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "../dyn_fixtures.h"
#include "dyn/lagrange.h"
#include "dyn/loads.h"
#include "dyn/newton.h"

enum { NFRAME = 600, NPASS = 25 };

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double q[NFRAME][13], qd[NFRAME][13], qdd[NFRAME][13];

static void make_frames(void)
{
    uint64_t s = 0x5eed5eedULL;
    double amp[13], w[13], ph[13], mid[13];
    for (size_t k = 0; k < 13; k++) {
        amp[k] = k < 3 ? fx_uniform(&s, 0.1, 0.6) : fx_uniform(&s, 0.2, 1.4);
        w[k] = fx_uniform(&s, 2.0, 14.0);
        ph[k] = fx_uniform(&s, 0.0, 6.28);
        mid[k] = k == 2 ? 1.0 : fx_uniform(&s, -0.4, 0.4);
    }
    for (size_t i = 0; i < NFRAME; i++) {
        const double t = (double)i / 240.0;
        for (size_t k = 0; k < 13; k++) {
            q[i][k] = mid[k] + amp[k] * sin(w[k] * t + ph[k]);
            qd[i][k] = amp[k] * w[k] * cos(w[k] * t + ph[k]);
            qdd[i][k] = -amp[k] * w[k] * w[k] * sin(w[k] * t + ph[k]);
        }
    }
}

/* Best microseconds per frame over NPASS passes; *check accumulates a result so the work
 * cannot be optimised away. */
static int time_lagrange(const dyn_model *m, double *us, double *check)
{
    double best = INFINITY;
    for (int p = 0; p < NPASS; p++) {
        const double t0 = seconds();
        for (size_t i = 0; i < NFRAME; i++) {
            dyn_lagrange_result r;
            if (dyn_lagrange_inverse(m, q[i], qd[i], qdd[i], &r)) return 1;
            *check += r.drive[DYN_MODEL_ARM_GH_AXIAL];
        }
        best = fmin(best, seconds() - t0);
    }
    *us = 1e6 * best / NFRAME;
    return 0;
}

static int time_newton(const dyn_model *m, double *us, double *check)
{
    double best = INFINITY;
    for (int p = 0; p < NPASS; p++) {
        const double t0 = seconds();
        for (size_t i = 0; i < NFRAME; i++) {
            dyn_newton_result r;
            if (dyn_newton_inverse(m, q[i], qd[i], qdd[i], &r)) return 1;
            *check += r.q[DYN_MODEL_ARM_GH_AXIAL];
        }
        best = fmin(best, seconds() - t0);
    }
    *us = 1e6 * best / NFRAME;
    return 0;
}

/* The loads alone: each frame's Newton-Euler result computed once, then NPASS passes of
 * dyn_loads_arm over them (the per-frame work compute_dyn adds to the Newton-Euler pass). */
static dyn_newton_result results[NFRAME];

static int time_loads(const dyn_model *m, double *us, double *check)
{
    for (size_t i = 0; i < NFRAME; i++)
        if (dyn_newton_inverse(m, q[i], qd[i], qdd[i], &results[i])) return 1;
    double best = INFINITY;
    for (int p = 0; p < NPASS; p++) {
        const double t0 = seconds();
        for (size_t i = 0; i < NFRAME; i++) {
            double v[DYN_LOADS_NVAL], pw[DYN_LOADS_NPOWER];
            if (dyn_loads_arm(m, &results[i], v, pw)) return 1;
            *check += v[DYN_LOADS_ELBOW * DYN_LOADS_NCOMP + 3] + pw[0];
        }
        best = fmin(best, seconds() - t0);
    }
    *us = 1e6 * best / NFRAME;
    return 0;
}

int main(void)
{
    make_frames();
    dyn_model_arm_param p = fx_arm(86.2, 0.145, 1);
    dyn_model with_ball_muscles, rigid_ball, rigid;
    if (dyn_model_arm_build(&p, &with_ball_muscles)) return 2;
    p.with_muscles = 0;
    if (dyn_model_arm_build(&p, &rigid_ball)) return 2;
    p.ball_mass = 0;
    if (dyn_model_arm_build(&p, &rigid)) return 2;

    double ne, lr, lm, ld, check = 0;
    if (time_newton(&rigid_ball, &ne, &check) || /* warm-up: caches, clock frequency */
        time_newton(&rigid_ball, &ne, &check) || time_lagrange(&rigid, &lr, &check) ||
        time_lagrange(&with_ball_muscles, &lm, &check) || time_loads(&rigid_ball, &ld, &check)) {
        fprintf(stderr, "bench_dyn: a frame failed\n");
        return 2;
    }
    /* 6,300 trials of about 2.5 s at 240 Hz, both models, on 2 cores. */
    const double cohort = 6300.0 * NFRAME * (ne + lm) * 1e-6 / 2.0;
    printf("newton-euler (ball)        %7.3f us/frame   (target < 2)\n", ne);
    printf("lagrange (rigid)           %7.3f us/frame   (target < 10)  ratio %.2f\n", lr, lr / ne);
    printf("lagrange (5 muscles, ball) %7.3f us/frame                 ratio %.2f\n", lm, lm / ne);
    printf("joint loads (36 + 9 powers) %7.3f us/frame                 ratio %.2f of newton-euler\n", ld, ld / ne);
    printf("cohort projection: 6,300 trials x %d frames, both models, 2 cores: %.1f s "
           "(target < 60)   [check %.3g]\n", NFRAME, cohort, check);
    return (ne < 2.0 && lr < 10.0 && lm < 10.0 && cohort < 60.0) ? 0 : 1;
}
