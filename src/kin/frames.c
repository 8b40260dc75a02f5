/* frames.c - joint centres, segment frames, left-handed mirror and segment lengths of
 * MODEL.md sections 1, 2 and 4.  The contract is in frames.h. */
#include "kin/frames.h"

#include <math.h>
#include <string.h>

#include "kin/vec3.h"

static const char *const frames_msg[KIN_FRAMES_NSTATUS] = {
    [KIN_FRAMES_OK] = "success",
    [KIN_FRAMES_EARG] = "invalid argument (NULL pointer or tolerance)",
    [KIN_FRAMES_ENAN] = "non-finite marker coordinate",
    [KIN_FRAMES_ECOINCIDENT] = "coincident markers: a segment direction is undefined",
    [KIN_FRAMES_ECOLLINEAR] = "lateral marker direction parallel to the long axis",
    [KIN_FRAMES_EPARALLEL] = "trunk lines T10-CLAV and C7-STRN nearly parallel",
    [KIN_FRAMES_EEMPTY] = "no usable frame for the trial mean",
};

const char *kin_frames_strerror(int status)
{
    if (status < 0 || status >= KIN_FRAMES_NSTATUS || !frames_msg[status])
        return "unknown kin_frames status";
    return frames_msg[status];
}

static void sub3(const double a[3], const double b[3], double c[3])
{
    for (int k = 0; k < 3; k++)
        c[k] = a[k] - b[k];
}

static void mid3(const double a[3], const double b[3], double c[3])
{
    for (int k = 0; k < 3; k++)
        c[k] = 0.5 * (a[k] + b[k]);
}

static double dist3(const double a[3], const double b[3])
{
    double d[3];
    sub3(a, b, d);
    return sqrt(kin_vec3_dot(d, d));
}

static int finite3(const double a[3])
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

static int tol_ok(const kin_frames_tol *tol)
{
    return tol && tol->min_len > 0.0 && isfinite(tol->min_len) && tol->min_sin > 0.0 &&
           tol->min_sin < 1.0;
}

/* Unit direction from b to a, ECOINCIDENT when shorter than min_len. */
static int unit_from(const double a[3], const double b[3], double min_len, double u[3])
{
    sub3(a, b, u);
    double n = sqrt(kin_vec3_dot(u, u));
    if (!(n >= min_len))
        return KIN_FRAMES_ECOINCIDENT;
    for (int k = 0; k < 3; k++)
        u[k] /= n;
    return KIN_FRAMES_OK;
}

/* Completes a frame from a unit long axis z and a lateral vector v: y = v made normal to z
 * and unit, x = y x z.  v must be at least min_len long (ECOINCIDENT) and make an angle with
 * z whose sine is at least min_sin (ECOLLINEAR). */
static int complete_frame(const double z[3], const double v[3], const kin_frames_tol *tol,
                          double R[9])
{
    double nv = sqrt(kin_vec3_dot(v, v));
    if (!(nv >= tol->min_len))
        return KIN_FRAMES_ECOINCIDENT;
    double p = kin_vec3_dot(v, z), y[3], x[3];
    for (int k = 0; k < 3; k++)
        y[k] = v[k] - p * z[k];
    double ny = sqrt(kin_vec3_dot(y, y));
    if (!(ny >= tol->min_sin * nv))
        return KIN_FRAMES_ECOLLINEAR;
    for (int k = 0; k < 3; k++)
        y[k] /= ny;
    kin_vec3_cross(y, z, x);
    for (int r = 0; r < 3; r++) {
        R[3 * r] = x[r];
        R[3 * r + 1] = y[r];
        R[3 * r + 2] = z[r];
    }
    return KIN_FRAMES_OK;
}

int kin_frames_line_midpoint(const double a0[3], const double a1[3], const double b0[3],
                             const double b1[3], const kin_frames_tol *tol, double mid[3])
{
    if (!a0 || !a1 || !b0 || !b1 || !mid || !tol_ok(tol))
        return KIN_FRAMES_EARG;
    if (!finite3(a0) || !finite3(a1) || !finite3(b0) || !finite3(b1))
        return KIN_FRAMES_ENAN;
    double u[3], v[3], w[3];
    sub3(a1, a0, u);
    sub3(b1, b0, v);
    sub3(a0, b0, w);
    double a = kin_vec3_dot(u, u), b = kin_vec3_dot(u, v), c = kin_vec3_dot(v, v), d = kin_vec3_dot(u, w), e = kin_vec3_dot(v, w);
    double ml2 = tol->min_len * tol->min_len;
    if (!(a >= ml2) || !(c >= ml2))
        return KIN_FRAMES_ECOINCIDENT;
    /* a c - b^2 = |u|^2 |v|^2 sin^2 of the angle between the lines. */
    double den = a * c - b * b;
    if (!(den >= tol->min_sin * tol->min_sin * a * c))
        return KIN_FRAMES_EPARALLEL;
    double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
    for (int k = 0; k < 3; k++)
        mid[k] = 0.5 * ((a0[k] + s * u[k]) + (b0[k] + t * v[k]));
    return KIN_FRAMES_OK;
}

int kin_frames_trunk(const kin_frames_markers *m, const kin_frames_tol *tol, kin_frames_frame *trunk)
{
    if (!m || !trunk || !tol_ok(tol))
        return KIN_FRAMES_EARG;
    int st = kin_frames_line_midpoint(m->t10, m->clav, m->c7, m->strn, tol, trunk->o);
    if (st)
        return st;
    double z[3], fwd[3], y[3], x[3];
    st = unit_from(m->c7, m->t10, tol->min_len, z);
    if (st)
        return st;
    sub3(m->clav, m->c7, fwd);
    double nf = sqrt(kin_vec3_dot(fwd, fwd));
    if (!(nf >= tol->min_len))
        return KIN_FRAMES_ECOINCIDENT;
    kin_vec3_cross(z, fwd, y);
    double ny = sqrt(kin_vec3_dot(y, y));
    if (!(ny >= tol->min_sin * nf))
        return KIN_FRAMES_ECOLLINEAR;
    for (int k = 0; k < 3; k++)
        y[k] /= ny;
    kin_vec3_cross(y, z, x);
    for (int r = 0; r < 3; r++) {
        trunk->R[3 * r] = x[r];
        trunk->R[3 * r + 1] = y[r];
        trunk->R[3 * r + 2] = z[r];
    }
    return KIN_FRAMES_OK;
}

int kin_frames_joint_centres(const kin_frames_markers *m, const kin_frames_tol *tol, double ejc[3],
                             double wjc[3])
{
    if (!m || !ejc || !wjc || !tol_ok(tol))
        return KIN_FRAMES_EARG;
    if (!finite3(m->relb) || !finite3(m->remp) || !finite3(m->rwra) || !finite3(m->rwrb))
        return KIN_FRAMES_ENAN;
    if (!(dist3(m->relb, m->remp) >= tol->min_len) || !(dist3(m->rwra, m->rwrb) >= tol->min_len))
        return KIN_FRAMES_ECOINCIDENT;
    mid3(m->relb, m->remp, ejc);
    mid3(m->rwra, m->rwrb, wjc);
    return KIN_FRAMES_OK;
}

int kin_frames_humerus(const double ghjc[3], const double ejc[3], const double relb[3],
                       const double remp[3], const kin_frames_tol *tol, kin_frames_frame *humerus)
{
    if (!ghjc || !ejc || !relb || !remp || !humerus || !tol_ok(tol))
        return KIN_FRAMES_EARG;
    if (!finite3(ghjc) || !finite3(ejc) || !finite3(relb) || !finite3(remp))
        return KIN_FRAMES_ENAN;
    double z[3], v[3];
    int st = unit_from(ghjc, ejc, tol->min_len, z);
    if (st)
        return st;
    sub3(remp, relb, v);
    st = complete_frame(z, v, tol, humerus->R);
    if (st)
        return st;
    memcpy(humerus->o, ghjc, sizeof humerus->o);
    return KIN_FRAMES_OK;
}

int kin_frames_forearm(const double ejc[3], const double wjc[3], const kin_frames_frame *humerus,
                       const kin_frames_tol *tol, kin_frames_frame *forearm)
{
    if (!ejc || !wjc || !humerus || !forearm || !tol_ok(tol))
        return KIN_FRAMES_EARG;
    if (!finite3(ejc) || !finite3(wjc))
        return KIN_FRAMES_ENAN;
    for (int k = 0; k < 9; k++)
        if (!isfinite(humerus->R[k]))
            return KIN_FRAMES_ENAN;
    double z[3];
    const double yh[3] = {humerus->R[1], humerus->R[4], humerus->R[7]};
    int st = unit_from(ejc, wjc, tol->min_len, z);
    if (st)
        return st;
    st = complete_frame(z, yh, tol, forearm->R);
    if (st)
        return st;
    memcpy(forearm->o, ejc, sizeof forearm->o);
    return KIN_FRAMES_OK;
}

int kin_frames_hand(const double wjc[3], const double rfin[3], const double rwra[3],
                    const double rwrb[3], const kin_frames_tol *tol, kin_frames_frame *hand)
{
    if (!wjc || !rfin || !rwra || !rwrb || !hand || !tol_ok(tol))
        return KIN_FRAMES_EARG;
    if (!finite3(wjc) || !finite3(rfin) || !finite3(rwra) || !finite3(rwrb))
        return KIN_FRAMES_ENAN;
    double z[3], v[3];
    int st = unit_from(wjc, rfin, tol->min_len, z);
    if (st)
        return st;
    sub3(rwrb, rwra, v);
    st = complete_frame(z, v, tol, hand->R);
    if (st)
        return st;
    memcpy(hand->o, wjc, sizeof hand->o);
    return KIN_FRAMES_OK;
}

int kin_frames_build(const kin_frames_markers *m, const double ghjc[3], const kin_frames_tol *tol,
                     kin_frames_segments *out)
{
    const kin_frames_tol def = KIN_FRAMES_TOL_DEFAULT;
    if (!tol)
        tol = &def;
    if (!m || !ghjc || !out)
        return KIN_FRAMES_EARG;
    int st = kin_frames_trunk(m, tol, &out->trunk);
    if (!st)
        st = kin_frames_joint_centres(m, tol, out->ejc, out->wjc);
    if (!st)
        st = kin_frames_humerus(ghjc, out->ejc, m->relb, m->remp, tol, &out->humerus);
    if (!st)
        st = kin_frames_forearm(out->ejc, out->wjc, &out->humerus, tol, &out->forearm);
    if (!st)
        st = kin_frames_hand(out->wjc, m->rfin, m->rwra, m->rwrb, tol, &out->hand);
    return st;
}

void kin_frames_mirror_points(double *xyz, size_t n)
{
    if (!xyz)
        return;
    for (size_t i = 0; i < n; i++)
        xyz[3 * i + 1] = -xyz[3 * i + 1];
}

void kin_frames_mirror_markers(kin_frames_markers *m)
{
    if (!m)
        return;
    double *pts[] = {m->c7,   m->t10,  m->clav, m->strn, m->rsaa, m->rsac,
                     m->rspc, m->relb, m->remp, m->rwra, m->rwrb, m->rfin};
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++)
        kin_frames_mirror_points(pts[k], 1);
}

/* The parts of a kin_frames_segments the lengths read. */
static int segments_finite(const kin_frames_segments *s)
{
    if (!finite3(s->ejc) || !finite3(s->wjc) || !finite3(s->trunk.o))
        return 0;
    for (int k = 0; k < 9; k++)
        if (!isfinite(s->trunk.R[k]))
            return 0;
    return 1;
}

int kin_frames_lengths(const kin_frames_markers *m, const kin_frames_segments *seg, const double *ghjc,
                       const unsigned char *valid, size_t n, double L[8], size_t *n_used)
{
    if (!m || !seg || !ghjc || !L)
        return KIN_FRAMES_EARG;
    /* Sums in the order L1..L7 (L8 copies L6). */
    double sum[7] = {0};
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        if (valid && !valid[i])
            continue;
        const kin_frames_markers *mi = m + i;
        const kin_frames_segments *si = seg + i;
        const double *g = ghjc + 3 * i;
        if (!finite3(g) || !segments_finite(si) || !finite3(mi->clav) || !finite3(mi->c7) ||
            !finite3(mi->relb) || !finite3(mi->remp) || !finite3(mi->rwra) ||
            !finite3(mi->rwrb) || !finite3(mi->rfin))
            continue;
        double d[3];
        const double zt[3] = {si->trunk.R[2], si->trunk.R[5], si->trunk.R[8]};
        sub3(g, si->trunk.o, d);
        sum[0] += kin_vec3_dot(d, zt);
        sum[1] += 0.5 * dist3(mi->clav, mi->c7);
        sum[2] += 0.5 * dist3(mi->relb, mi->remp);
        sum[3] += dist3(g, si->ejc);
        sum[4] += dist3(si->ejc, si->wjc);
        sum[5] += 0.5 * dist3(mi->rwra, mi->rwrb);
        sum[6] += 2.0 * dist3(si->wjc, mi->rfin);
        used++;
    }
    if (n_used)
        *n_used = used;
    if (used == 0)
        return KIN_FRAMES_EEMPTY;
    for (int k = 0; k < 7; k++)
        L[k] = sum[k] / (double)used;
    L[7] = L[5];
    return KIN_FRAMES_OK;
}
