/* loads.c - joint loads, powers, peaks and energies of the arm (MODEL.md 4b; see loads.h).
 * The sums over the distal chain are newton.c's; here they are only resolved in segment
 * axes, dotted with the joint's velocities, and reduced over a window. */
#include "dyn/loads.h"

#include <math.h>
#include <string.h>

static const char *const loads_messages[DYN_LOADS_NSTATUS] = {
    [DYN_LOADS_OK] = "success",
    [DYN_LOADS_EINVAL] = "loads: NULL pointer, not the arm model, or a bad frame range",
};

const char *dyn_loads_strerror(int status)
{
    if (status < 0 || status >= DYN_LOADS_NSTATUS) return "loads: unknown status";
    return loads_messages[status];
}

/* The distal and proximal body of each joint in dyn_model_arm_build's tree. */
static const int joint_distal[DYN_LOADS_NJOINT] = {DYN_MODEL_ARM_UPPER, DYN_MODEL_ARM_FORE, DYN_MODEL_ARM_HAND};
static const int joint_proximal[DYN_LOADS_NJOINT] = {DYN_MODEL_ARM_TRUNK, DYN_MODEL_ARM_UPPER, DYN_MODEL_ARM_FORE};

/* out = R' x: a lab vector in the axes of the body whose lab <- body matrix is R. */
static void to_body(const double R[3][3], const double x[3], double out[3])
{
    for (int c = 0; c < 3; c++) out[c] = R[0][c] * x[0] + R[1][c] * x[1] + R[2][c] * x[2];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int is_arm(const dyn_model *m)
{
    if (m->nbody != DYN_MODEL_ARM_NBODY) return 0;
    for (int j = 0; j < DYN_LOADS_NJOINT; j++)
        if (m->body[joint_distal[j]].parent != joint_proximal[j]) return 0;
    return m->body[DYN_MODEL_ARM_TRUNK].parent == DYN_MODEL_GROUND;
}

int dyn_loads_arm(const dyn_model *m, const dyn_newton_result *nr, double val[DYN_LOADS_NVAL],
                  double power[DYN_LOADS_NPOWER])
{
    if (!m || !nr || !val || !power || !is_arm(m) || nr->nbody != m->nbody) return DYN_LOADS_EINVAL;
    for (int j = 0; j < DYN_LOADS_NJOINT; j++) {
        const int d = joint_distal[j], p = joint_proximal[j];
        const double *F = nr->force[d], *M = nr->moment[d];
        double *v = &val[j * DYN_LOADS_NCOMP];
        to_body(nr->rot[d], F, &v[0]);
        to_body(nr->rot[d], M, &v[3]);
        to_body(nr->rot[p], F, &v[6]);
        to_body(nr->rot[p], M, &v[9]);
        double wrel[3];
        for (int k = 0; k < 3; k++) wrel[k] = nr->omega[d][k] - nr->omega[p][k];
        power[j] = dot3(F, nr->origin_vel[d]);
        power[DYN_LOADS_NJOINT + j] = dot3(M, wrel);
        power[2 * DYN_LOADS_NJOINT + j] = dot3(M, nr->omega[p]);
    }
    return DYN_LOADS_OK;
}

int dyn_loads_arm_slot(const dyn_newton_result *nr, double *deg)
{
    if (!nr || !deg || nr->nbody <= DYN_MODEL_ARM_FORE) return DYN_LOADS_EINVAL;
    /* d = -z_f, the forearm from elbow to wrist; z_f is column 2 of the forearm's matrix. */
    const double dy = -nr->rot[DYN_MODEL_ARM_FORE][1][2], dz = -nr->rot[DYN_MODEL_ARM_FORE][2][2];
    *deg = atan2(dz, -dy) * (180.0 / M_PI);
    return DYN_LOADS_OK;
}

double dyn_loads_frame_pct(double f, const size_t ev_frame[4], const double ev_pct[4])
{
    /* The first piece whose end is at or after f (the last one beyond MIR). */
    int k = 0;
    while (k < 2 && f > (double)ev_frame[k + 1]) k++;
    const double f0 = (double)ev_frame[k], f1 = (double)ev_frame[k + 1];
    if (f1 == f0) return ev_pct[k + 1]; /* two events on one frame: f is that frame */
    return ev_pct[k] + (ev_pct[k + 1] - ev_pct[k]) * (f - f0) / (f1 - f0);
}

int dyn_loads_peak(const double *x, size_t n, size_t stride, size_t from, size_t to,
                   double *max, size_t *max_at, double *min, size_t *min_at)
{
    if (!x || !max || !max_at || !min || !min_at || stride == 0 || from > to || to >= n)
        return DYN_LOADS_EINVAL;
    *max = *min = NAN;
    *max_at = *min_at = (size_t)-1;
    for (size_t i = from; i <= to; i++) {
        const double v = x[i * stride];
        if (isnan(v)) continue;
        if (*max_at == (size_t)-1 || v > *max) {
            *max = v;
            *max_at = i;
        }
        if (*min_at == (size_t)-1 || v < *min) {
            *min = v;
            *min_at = i;
        }
    }
    return DYN_LOADS_OK;
}

int dyn_loads_energy(const double *p, const double *p2, size_t n, size_t stride, size_t from, size_t to,
                     double h, double *net, double *pos, double *neg, size_t *skipped)
{
    if (!p || !net || !pos || !neg || !skipped || stride == 0 || !(h > 0) || from > to || to >= n)
        return DYN_LOADS_EINVAL;
    double sp = 0, sn = 0;
    size_t bad = 0;
    for (size_t i = from; i < to; i++) {
        const double a = p[i * stride] + (p2 ? p2[i * stride] : 0.0);
        const double b = p[(i + 1) * stride] + (p2 ? p2[(i + 1) * stride] : 0.0);
        if (!isfinite(a) || !isfinite(b)) {
            bad++;
            continue;
        }
        if (a >= 0 && b >= 0) {
            sp += 0.5 * h * (a + b);
        } else if (a <= 0 && b <= 0) {
            sn -= 0.5 * h * (a + b);
        } else {
            /* The line crosses zero at the fraction a / (a - b) of the interval. */
            const double t = a / (a - b);
            const double first = 0.5 * h * t * a, second = 0.5 * h * (1.0 - t) * b;
            if (a > 0) {
                sp += first;
                sn -= second;
            } else {
                sn -= first;
                sp += second;
            }
        }
    }
    *pos = sp;
    *neg = sn;
    *net = sp - sn;
    *skipped = bad;
    return DYN_LOADS_OK;
}

int dyn_loads_arm_energy(const double *power, size_t n, size_t from, size_t to, double h,
                         double out[DYN_LOADS_NJOINT][3], size_t *skipped)
{
    if (!power || !out || !skipped) return DYN_LOADS_EINVAL;
    *skipped = 0;
    for (int j = 0; j < DYN_LOADS_NJOINT; j++) {
        double net, pos, neg;
        size_t sk;
        int rc = dyn_loads_energy(power + j, power + 2 * DYN_LOADS_NJOINT + j, n, DYN_LOADS_NPOWER, from, to, h,
                                  &net, &pos, &neg, &sk);
        if (rc) return rc;
        const double given_up = net;
        *skipped += sk;
        rc = dyn_loads_energy(power + DYN_LOADS_NJOINT + j, NULL, n, DYN_LOADS_NPOWER, from, to, h, &net, &pos,
                              &neg, &sk);
        if (rc) return rc;
        out[j][0] = given_up - neg;
        out[j][1] = pos;
        out[j][2] = neg;
        *skipped += sk;
    }
    return DYN_LOADS_OK;
}
