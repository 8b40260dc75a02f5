/* com.c - hip, knee and ankle joint centres, knee flexion, the whole-body centre of mass and
 * the per-trial lead-knee and centre-of-gravity measures (definitions and contract in com.h). */
#include "kin/com.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/cardan.h"
#include "kin/deriv.h"
#include "kin/frames.h"
#include "kin/lower.h"
#include "kin/vec3.h"

static const char *const com_msg[KIN_COM_NSTATUS] = {
    [KIN_COM_OK] = "success",
    [KIN_COM_EARG] = "invalid argument (NULL pointer, zero size, bad rate, offset or parameter)",
    [KIN_COM_ENAN] = "non-finite or missing point",
    [KIN_COM_EGEOM] = "coincident points or a wand on the joint's line: the joint centre cannot be built",
    [KIN_COM_ENOMEM] = "out of memory",
};

const char *kin_com_strerror(int status)
{
    if (status < 0 || status >= KIN_COM_NSTATUS || !com_msg[status])
        return "unknown kin_com status";
    return com_msg[status];
}

/* ---- parameters ---------------------------------------------------------------------- */

static const struct {
    const char *name;
    size_t off;
} com_param[] = {
    {"hjc_harrington_ap_pd", offsetof(kin_com_params, hjc_ap_pd)},
    {"hjc_harrington_ap_0_m", offsetof(kin_com_params, hjc_ap_0)},
    {"hjc_harrington_sup_pw", offsetof(kin_com_params, hjc_sup_pw)},
    {"hjc_harrington_sup_0_m", offsetof(kin_com_params, hjc_sup_0)},
    {"hjc_harrington_lat_pw", offsetof(kin_com_params, hjc_lat_pw)},
    {"hjc_harrington_lat_0_m", offsetof(kin_com_params, hjc_lat_0)},
    {"knee_marker_offset_m", offsetof(kin_com_params, knee_offset_m)},
    {"ankle_marker_offset_m", offsetof(kin_com_params, ankle_offset_m)},
    {"ghjc_offset_factor", offsetof(kin_com_params, glove_offset)},
    {"mass_fraction_head_deleva", offsetof(kin_com_params, mass) + KIN_COM_HEAD * sizeof(double)},
    {"mass_fraction_trunk_deleva", offsetof(kin_com_params, mass) + KIN_COM_TRUNK * sizeof(double)},
    {"mass_fraction_upper_arm_deleva", offsetof(kin_com_params, mass) + KIN_COM_UPPER_ARM * sizeof(double)},
    {"mass_fraction_forearm_deleva", offsetof(kin_com_params, mass) + KIN_COM_FOREARM * sizeof(double)},
    {"mass_fraction_hand_deleva", offsetof(kin_com_params, mass) + KIN_COM_HAND * sizeof(double)},
    {"mass_fraction_thigh_deleva", offsetof(kin_com_params, mass) + KIN_COM_THIGH * sizeof(double)},
    {"mass_fraction_shank_deleva", offsetof(kin_com_params, mass) + KIN_COM_SHANK * sizeof(double)},
    {"mass_fraction_foot_deleva", offsetof(kin_com_params, mass) + KIN_COM_FOOT * sizeof(double)},
    {"com_fraction_trunk_deleva", offsetof(kin_com_params, com) + KIN_COM_TRUNK * sizeof(double)},
    {"com_fraction_upper_arm_deleva", offsetof(kin_com_params, com) + KIN_COM_UPPER_ARM * sizeof(double)},
    {"com_fraction_forearm_deleva", offsetof(kin_com_params, com) + KIN_COM_FOREARM * sizeof(double)},
    {"com_fraction_hand_deleva", offsetof(kin_com_params, com) + KIN_COM_HAND * sizeof(double)},
    {"com_fraction_thigh_deleva", offsetof(kin_com_params, com) + KIN_COM_THIGH * sizeof(double)},
    {"com_fraction_shank_deleva", offsetof(kin_com_params, com) + KIN_COM_SHANK * sizeof(double)},
    {"com_fraction_foot_deleva", offsetof(kin_com_params, com) + KIN_COM_FOOT * sizeof(double)},
};
#define NPARAM (sizeof com_param / sizeof com_param[0])

size_t kin_com_param_count(void)
{
    return NPARAM;
}

const char *kin_com_param_name(size_t i)
{
    return i < NPARAM ? com_param[i].name : NULL;
}

double *kin_com_param_slot(kin_com_params *p, size_t i)
{
    return p && i < NPARAM ? (double *)((char *)p + com_param[i].off) : NULL;
}

/* ---- vectors ------------------------------------------------------------------------- */

static int finite3(const double *a)
{
    return a && isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

static void sub3(const double a[3], const double b[3], double c[3])
{
    for (int k = 0; k < 3; k++)
        c[k] = a[k] - b[k];
}

static double norm3(const double a[3])
{
    return sqrt(kin_vec3_dot(a, a));
}

/* out = a + f (b - a) */
static void lerp3(const double a[3], const double b[3], double f, double out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = a[k] + f * (b[k] - a[k]);
}

/* ---- joint centres and the knee ------------------------------------------------------ */

int kin_com_hjc(const double lasi[3], const double rasi[3], const double lpsi[3], const double rpsi[3],
                const kin_com_params *p, double left[3], double right[3])
{
    if (!lasi || !rasi || !lpsi || !rpsi || !p || !left || !right)
        return KIN_COM_EARG;
    kin_frames_frame pf;
    int rc = kin_lower_pelvis(lasi, rasi, lpsi, rpsi, NULL, &pf);
    if (rc == KIN_LOWER_ENAN)
        return KIN_COM_ENAN;
    if (rc)
        return KIN_COM_EGEOM;
    double d[3], mp[3];
    sub3(lasi, rasi, d);
    double pw = norm3(d);
    lerp3(lpsi, rpsi, 0.5, mp);
    sub3(pf.o, mp, d);
    double pd = norm3(d);
    double x = p->hjc_ap_pd * pd + p->hjc_ap_0, z = p->hjc_sup_pw * pw + p->hjc_sup_0;
    double lat = p->hjc_lat_pw * pw + p->hjc_lat_0;
    for (int r = 0; r < 3; r++) {
        double base = pf.o[r] + x * pf.R[3 * r] + z * pf.R[3 * r + 2];
        left[r] = base + lat * pf.R[3 * r + 1];
        right[r] = base - lat * pf.R[3 * r + 1];
    }
    return KIN_COM_OK;
}

int kin_com_chord(const double a[3], const double w[3], const double m[3], double offset, double jc[3])
{
    if (!a || !w || !m || !jc || !(offset >= 0) || !isfinite(offset))
        return KIN_COM_EARG;
    if (!finite3(a) || !finite3(w) || !finite3(m))
        return KIN_COM_ENAN;
    double e1[3], e2[3];
    sub3(a, m, e1);
    double d = norm3(e1);
    if (!(d > offset) || !(d > 1e-9))
        return KIN_COM_EGEOM;
    for (int k = 0; k < 3; k++)
        e1[k] /= d;
    sub3(w, m, e2);
    double p = kin_vec3_dot(e2, e1);
    for (int k = 0; k < 3; k++)
        e2[k] -= p * e1[k];
    double n = norm3(e2);
    if (!(n > 1e-6 * d))
        return KIN_COM_EGEOM;
    double c = offset / d, s = sqrt(fmax(0.0, 1.0 - c * c));
    for (int k = 0; k < 3; k++)
        jc[k] = m[k] + offset * (c * e1[k] - s * e2[k] / n);
    return KIN_COM_OK;
}

int kin_com_knee_flexion(const double hjc[3], const double kjc[3], const double ajc[3], const double kne[3], int left,
                         double *flexion)
{
    if (!hjc || !kjc || !ajc || !kne || !flexion)
        return KIN_COM_EARG;
    if (!finite3(hjc) || !finite3(kjc) || !finite3(ajc) || !finite3(kne))
        return KIN_COM_ENAN;
    double k[3], t[3], s[3];
    sub3(kne, kjc, k);
    double nk = norm3(k);
    if (!(nk > 1e-9))
        return KIN_COM_EGEOM;
    for (int i = 0; i < 3; i++)
        k[i] /= left ? nk : -nk;
    sub3(hjc, kjc, t);
    sub3(kjc, ajc, s);
    double pt = kin_vec3_dot(t, k), ps = kin_vec3_dot(s, k);
    for (int i = 0; i < 3; i++) {
        t[i] -= pt * k[i];
        s[i] -= ps * k[i];
    }
    if (!(norm3(t) > 1e-9) || !(norm3(s) > 1e-9))
        return KIN_COM_EGEOM;
    double ts[3];
    kin_vec3_cross(t, s, ts);
    *flexion = atan2(kin_vec3_dot(ts, k), kin_vec3_dot(t, s));
    return KIN_COM_OK;
}

int kin_com_thigh(const double hjc[3], const double kjc[3], const double kne[3], int left, kin_frames_frame *thigh)
{
    if (!hjc || !kjc || !kne || !thigh)
        return KIN_COM_EARG;
    if (!finite3(hjc) || !finite3(kjc) || !finite3(kne))
        return KIN_COM_ENAN;
    double z[3], y[3], x[3];
    sub3(hjc, kjc, z);
    double nz = norm3(z);
    if (!(nz > 1e-9))
        return KIN_COM_EGEOM;
    for (int k = 0; k < 3; k++)
        z[k] /= nz;
    if (left)
        sub3(kne, kjc, y);
    else
        sub3(kjc, kne, y);
    double py = kin_vec3_dot(y, z);
    for (int k = 0; k < 3; k++)
        y[k] -= py * z[k];
    double ny = norm3(y);
    if (!(ny > 1e-9))
        return KIN_COM_EGEOM;
    for (int k = 0; k < 3; k++)
        y[k] /= ny;
    kin_vec3_cross(y, z, x);
    for (int r = 0; r < 3; r++) {
        thigh->R[3 * r] = x[r];
        thigh->R[3 * r + 1] = y[r];
        thigh->R[3 * r + 2] = z[r];
        thigh->o[r] = hjc[r];
    }
    return KIN_COM_OK;
}

int kin_com_hip(const double R_pelvis[9], const double R_thigh[9], int left, double ang[3])
{
    if (!R_pelvis || !R_thigh || !ang)
        return KIN_COM_EARG;
    double rel[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double v = 0;
            for (int k = 0; k < 3; k++)
                v += R_pelvis[3 * k + r] * R_thigh[3 * k + c];
            rel[3 * r + c] = v;
        }
    double q[3];
    int rc = kin_cardan_decompose(KIN_CARDAN_YXZ, rel, KIN_CARDAN_LOCK_COS_DEFAULT, q);
    if (rc == KIN_CARDAN_ENAN)
        return KIN_COM_ENAN;
    if (rc)
        return KIN_COM_EGEOM;
    const double s = left ? 1.0 : -1.0;
    ang[0] = -q[0];
    ang[1] = s * q[1];
    ang[2] = -s * q[2];
    return KIN_COM_OK;
}

/* ---- the whole body ------------------------------------------------------------------ */

int kin_com_body(const kin_com_points *pt, const kin_com_params *p, double com[3])
{
    if (!pt || !p || !com)
        return KIN_COM_EARG;
    const double *all[] = {pt->head[0], pt->head[1], pt->head[2], pt->head[3], pt->clav, pt->c7, pt->t10,
                           pt->hjc_l, pt->hjc_r, pt->kjc_l, pt->kjc_r, pt->ank_l, pt->ank_r, pt->hee_l,
                           pt->hee_r, pt->toe_l, pt->toe_r, pt->ghjc, pt->relb, pt->remp, pt->rwra,
                           pt->rwrb, pt->rfin, pt->lsho, pt->lelb, pt->lwra, pt->lwrb, pt->lfin};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (!finite3(all[i]))
            return KIN_COM_ENAN;
    double total = p->mass[KIN_COM_HEAD] + p->mass[KIN_COM_TRUNK];
    for (int s = KIN_COM_UPPER_ARM; s < KIN_COM_NSEG; s++)
        total += 2.0 * p->mass[s];
    if (!(total > 0) || !isfinite(total))
        return KIN_COM_EARG;
    double up[3];
    sub3(pt->c7, pt->t10, up);
    double nu = norm3(up);
    if (!(nu > 1e-9))
        return KIN_COM_EGEOM;
    double sum[3] = {0, 0, 0}, g[3];
#define ADD(seg, a, b)                                 \
    do {                                               \
        lerp3((a), (b), p->com[(seg)], g);             \
        for (int k_ = 0; k_ < 3; k_++)                 \
            sum[k_] += p->mass[(seg)] * g[k_];         \
    } while (0)
    for (int k = 0; k < 3; k++)
        sum[k] += p->mass[KIN_COM_HEAD] * 0.25 * (pt->head[0][k] + pt->head[1][k] + pt->head[2][k] + pt->head[3][k]);
    double midh[3], ejc_r[3], wjc_r[3], sjc_l[3], wjc_l[3], d[3];
    lerp3(pt->hjc_l, pt->hjc_r, 0.5, midh);
    lerp3(pt->relb, pt->remp, 0.5, ejc_r);
    lerp3(pt->rwra, pt->rwrb, 0.5, wjc_r);
    lerp3(pt->lwra, pt->lwrb, 0.5, wjc_l);
    sub3(pt->lsho, pt->lelb, d);
    double drop = p->glove_offset * norm3(d) / nu;
    for (int k = 0; k < 3; k++)
        sjc_l[k] = pt->lsho[k] - drop * up[k];
    ADD(KIN_COM_TRUNK, pt->clav, midh);
    ADD(KIN_COM_UPPER_ARM, pt->ghjc, ejc_r);
    ADD(KIN_COM_FOREARM, ejc_r, wjc_r);
    ADD(KIN_COM_HAND, wjc_r, pt->rfin);
    ADD(KIN_COM_UPPER_ARM, sjc_l, pt->lelb);
    ADD(KIN_COM_FOREARM, pt->lelb, wjc_l);
    ADD(KIN_COM_HAND, wjc_l, pt->lfin);
    ADD(KIN_COM_THIGH, pt->hjc_l, pt->kjc_l);
    ADD(KIN_COM_THIGH, pt->hjc_r, pt->kjc_r);
    ADD(KIN_COM_SHANK, pt->kjc_l, pt->ank_l);
    ADD(KIN_COM_SHANK, pt->kjc_r, pt->ank_r);
    ADD(KIN_COM_FOOT, pt->hee_l, pt->toe_l);
    ADD(KIN_COM_FOOT, pt->hee_r, pt->toe_r);
#undef ADD
    for (int k = 0; k < 3; k++)
        com[k] = sum[k] / total;
    return KIN_COM_OK;
}

/* ---- a trial ------------------------------------------------------------------------- */

/* Frame i of an n x 3 series, or NULL when the series is absent or the sample not finite. */
static const double *at(const double *x, size_t i)
{
    return x && finite3(x + 3 * i) ? x + 3 * i : NULL;
}

static int params_ok(const kin_com_params *p)
{
    for (size_t i = 0; i < NPARAM; i++)
        if (!isfinite(*kin_com_param_slot((kin_com_params *)p, i)))
            return 0;
    return p->knee_offset_m >= 0 && p->ankle_offset_m >= 0;
}

/* Largest finite value of x[a..b], NaN when there is none. */
static double max_in(const double *x, size_t a, size_t b)
{
    double m = NAN;
    for (size_t i = a; i <= b; i++)
        if (isfinite(x[i]) && !(x[i] <= m))
            m = x[i];
    return m;
}

void kin_com_result_nan(kin_com_result *r)
{
    if (!r)
        return;
    r->knee_flexion_fp = r->knee_flexion_br = r->knee_ext_vel_fp = r->knee_ext_vel_br = NAN;
    r->knee_ext_vel_max = r->knee_ext_fp_br = r->cog_vel_max = r->cog_vel_pkh = r->torso_rotation_min = NAN;
    for (int leg = 0; leg < 2; leg++)
        for (int e = 0; e < 2; e++)
            for (int k = 0; k < 3; k++)
                r->hip[leg][e][k] = NAN;
}

int kin_com_run(const kin_com_trial *in, const kin_com_params *p, kin_com_result *out)
{
    if (!in || !p || !out || !in->throw_dir || in->n < 3 || !(in->rate_hz > 0) || !isfinite(in->rate_hz) ||
        !params_ok(p) || in->fp > in->br || in->br > in->mir || in->mir >= in->n ||
        (in->pkh != (size_t)-1 && in->pkh >= in->n) || (in->trunk_rotation && in->rot_stride == 0))
        return KIN_COM_EARG;
    double h = hypot(in->throw_dir[0], in->throw_dir[1]);
    if (!(h > 1e-9) || !isfinite(h))
        return KIN_COM_EARG;
    const double u[3] = {in->throw_dir[0] / h, in->throw_dir[1] / h, 0.0};
    kin_com_result r;
    kin_com_result_nan(&r);
    const size_t n = in->n;
    double *flex = malloc(4 * n * sizeof *flex);
    if (!flex)
        return KIN_COM_ENOMEM;
    double *vflex = flex + n, *cu = flex + 2 * n, *vcu = flex + 3 * n;
    for (size_t i = 0; i < n; i++) {
        flex[i] = cu[i] = NAN;
        double hl[3], hr[3], kl[3], kr[3], al[3], c[3];
        int hip = !kin_com_hjc(at(in->lasi, i), at(in->rasi, i), at(in->lpsi, i), at(in->rpsi, i), p, hl, hr);
        int knee_l = hip && at(in->lthi, i) && at(in->lkne, i) &&
                     !kin_com_chord(hl, in->lthi + 3 * i, in->lkne + 3 * i, p->knee_offset_m, kl);
        int knee_r = hip && at(in->rthi, i) && at(in->rkne, i) &&
                     !kin_com_chord(hr, in->rthi + 3 * i, in->rkne + 3 * i, p->knee_offset_m, kr);
        int ank_l = knee_l && at(in->ltib, i) && at(in->lank, i) &&
                    !kin_com_chord(kl, in->ltib + 3 * i, in->lank + 3 * i, p->ankle_offset_m, al);
        double f;
        if (ank_l && !kin_com_knee_flexion(hl, kl, al, in->lkne + 3 * i, 1, &f))
            flex[i] = f;
        for (int e = 0; e < 2 && hip; e++) {
            if (i != (e ? in->br : in->fp))
                continue;
            kin_frames_frame pf, th;
            double ang[3];
            if (kin_lower_pelvis(in->lasi + 3 * i, in->rasi + 3 * i, in->lpsi + 3 * i, in->rpsi + 3 * i, NULL, &pf))
                continue;
            if (knee_l && !kin_com_thigh(hl, kl, in->lkne + 3 * i, 1, &th) && !kin_com_hip(pf.R, th.R, 1, ang))
                memcpy(r.hip[0][e], ang, sizeof ang);
            if (knee_r && !kin_com_thigh(hr, kr, in->rkne + 3 * i, 0, &th) && !kin_com_hip(pf.R, th.R, 0, ang))
                memcpy(r.hip[1][e], ang, sizeof ang);
        }
        if (knee_l && knee_r) {
            kin_com_points pt = {
                .head = {at(in->lfhd, i), at(in->rfhd, i), at(in->lbhd, i), at(in->rbhd, i)},
                .clav = at(in->clav, i), .c7 = at(in->c7, i), .t10 = at(in->t10, i),
                .hjc_l = hl, .hjc_r = hr, .kjc_l = kl, .kjc_r = kr,
                .ank_l = at(in->lank, i), .ank_r = at(in->rank, i), .hee_l = at(in->lhee, i), .hee_r = at(in->rhee, i),
                .toe_l = at(in->ltoe, i), .toe_r = at(in->rtoe, i),
                .ghjc = at(in->ghjc, i), .relb = at(in->relb, i), .remp = at(in->remp, i), .rwra = at(in->rwra, i),
                .rwrb = at(in->rwrb, i), .rfin = at(in->rfin, i),
                .lsho = at(in->lsho, i), .lelb = at(in->lelb, i), .lwra = at(in->lwra, i), .lwrb = at(in->lwrb, i),
                .lfin = at(in->lfin, i)};
            if (!kin_com_body(&pt, p, c))
                cu[i] = kin_vec3_dot(c, u);
        }
    }
    const double dt = 1.0 / in->rate_hz;
    if (!kin_deriv_central(flex, n, dt, KIN_DERIV_END_ONE_SIDED, vflex, NULL)) {
        for (size_t i = 0; i < n; i++)
            vflex[i] = -vflex[i];
        r.knee_flexion_fp = flex[in->fp];
        r.knee_flexion_br = flex[in->br];
        r.knee_ext_vel_fp = vflex[in->fp];
        r.knee_ext_vel_br = vflex[in->br];
        r.knee_ext_vel_max = max_in(vflex, in->fp, in->mir);
        r.knee_ext_fp_br = r.knee_flexion_fp - r.knee_flexion_br;
    }
    if (!kin_deriv_central(cu, n, dt, KIN_DERIV_END_ONE_SIDED, vcu, NULL)) {
        r.cog_vel_max = max_in(vcu, 0, in->br);
        if (in->pkh != (size_t)-1)
            r.cog_vel_pkh = vcu[in->pkh];
    }
    if (in->trunk_rotation) {
        double m = NAN;
        for (size_t i = 0; i <= in->fp; i++) {
            double v = in->trunk_rotation[i * in->rot_stride];
            if (isfinite(v) && !(v >= m))
                m = v;
        }
        r.torso_rotation_min = m;
    }
    free(flex);
    *out = r;
    return KIN_COM_OK;
}
