/* lower.c - pelvis frame, stride, force-plate ground reaction force in the lab and its
 * peaks (the definitions and the contract are in lower.h). */
#include "kin/lower.h"

#include <math.h>
#include <string.h>

#include "kin/vec3.h"

static const char *const lower_msg[KIN_LOWER_NSTATUS] = {
    [KIN_LOWER_OK] = "success",
    [KIN_LOWER_EARG] = "invalid argument (NULL pointer, zero size or bad rate)",
    [KIN_LOWER_ENAN] = "non-finite marker coordinate",
    [KIN_LOWER_EGEOM] = "coincident markers or plate corners: the axes cannot be built",
    [KIN_LOWER_ETYPE] = "force plate type not 1-4, or too few channels for its type",
    [KIN_LOWER_ECAL] = "type 4 force plate without a usable calibration matrix",
    [KIN_LOWER_EEMPTY] = "no finite sample",
};

const char *kin_lower_strerror(int status)
{
    if (status < 0 || status >= KIN_LOWER_NSTATUS || !lower_msg[status])
        return "unknown kin_lower status";
    return lower_msg[status];
}

static int finite3(const double a[3])
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

/* x = unit(a); y = unit(part of b normal to x); z = x y.  Columns of R.  -1 when a or the
 * normal part of b is shorter than min_len (relative to |b| for b). */
static int axes(const double a[3], const double b[3], double min_len, double R[9])
{
    double na = sqrt(kin_vec3_dot(a, a));
    if (!(na >= min_len))
        return -1;
    double x[3] = {a[0] / na, a[1] / na, a[2] / na}, y[3], z[3];
    double p = kin_vec3_dot(b, x);
    for (int k = 0; k < 3; k++)
        y[k] = b[k] - p * x[k];
    double ny = sqrt(kin_vec3_dot(y, y));
    if (!(ny >= min_len))
        return -1;
    for (int k = 0; k < 3; k++)
        y[k] /= ny;
    kin_vec3_cross(x, y, z);
    for (int r = 0; r < 3; r++) {
        R[3 * r] = x[r];
        R[3 * r + 1] = y[r];
        R[3 * r + 2] = z[r];
    }
    return 0;
}

int kin_lower_pelvis(const double lasi[3], const double rasi[3], const double lpsi[3],
                     const double rpsi[3], const kin_frames_tol *tol, kin_frames_frame *pelvis)
{
    const kin_frames_tol def = KIN_FRAMES_TOL_DEFAULT;
    if (!tol)
        tol = &def;
    if (!lasi || !rasi || !lpsi || !rpsi || !pelvis || !(tol->min_len > 0))
        return KIN_LOWER_EARG;
    if (!finite3(lasi) || !finite3(rasi) || !finite3(lpsi) || !finite3(rpsi))
        return KIN_LOWER_ENAN;
    double y[3], fwd[3], o[3], R[9];
    for (int k = 0; k < 3; k++) {
        y[k] = lasi[k] - rasi[k];
        o[k] = 0.5 * (lasi[k] + rasi[k]);
        fwd[k] = o[k] - 0.5 * (lpsi[k] + rpsi[k]);
    }
    /* axes() builds x from its first argument: build (y, x) and reorder to x, y, z. */
    double Q[9];
    if (axes(y, fwd, tol->min_len, Q))
        return KIN_LOWER_EGEOM;
    /* Q's columns: y_p, x_p, y_p x x_p = -z_p. */
    for (int r = 0; r < 3; r++) {
        R[3 * r] = Q[3 * r + 1];
        R[3 * r + 1] = Q[3 * r];
        R[3 * r + 2] = -Q[3 * r + 2];
    }
    memcpy(pelvis->R, R, sizeof R);
    memcpy(pelvis->o, o, sizeof o);
    return KIN_LOWER_OK;
}

/* The horizontal unit throw direction u and the glove side v = Z x u. */
static int heading(const double throw_dir[3], double u[3], double v[3])
{
    if (!throw_dir || !finite3(throw_dir))
        return -1;
    double h = hypot(throw_dir[0], throw_dir[1]);
    if (!(h > 1e-9))
        return -1;
    u[0] = throw_dir[0] / h;
    u[1] = throw_dir[1] / h;
    u[2] = 0;
    v[0] = -u[1];
    v[1] = u[0];
    v[2] = 0;
    return 0;
}

int kin_lower_stride(const double rear_ankle[3], const double lead_ankle[3],
                     const double throw_dir[3], double *length, double *angle)
{
    double u[3], v[3];
    if (!rear_ankle || !lead_ankle || !length || !angle || heading(throw_dir, u, v))
        return KIN_LOWER_EARG;
    if (!finite3(rear_ankle) || !finite3(lead_ankle))
        return KIN_LOWER_ENAN;
    double d[3] = {lead_ankle[0] - rear_ankle[0], lead_ankle[1] - rear_ankle[1], 0};
    *length = kin_vec3_dot(d, u);
    *angle = atan2(-kin_vec3_dot(d, v), kin_vec3_dot(d, u));
    return KIN_LOWER_OK;
}

size_t kin_lower_cal_columns(size_t n_cal, size_t n_chan)
{
    if (n_chan == 0)
        return 0;
    size_t k = (size_t)llround(sqrt((double)n_cal));
    if (k * k == n_cal && k >= n_chan)
        return k;
    return n_cal >= 3 * n_chan ? n_chan : 0;
}

int kin_lower_plate_grf(int type, const double *const *chan, size_t n_chan, size_t n,
                        const double *cal, size_t n_cal, const double corners[12], double *grf)
{
    if (!chan || !corners || !grf || n == 0)
        return KIN_LOWER_EARG;
    size_t need = type == 3 ? 8 : 6;
    if (type < 1 || type > 4 || n_chan < need)
        return KIN_LOWER_ETYPE;
    for (size_t c = 0; c < n_chan; c++)
        if (!chan[c])
            return KIN_LOWER_EARG;
    size_t cols = type == 4 && cal ? kin_lower_cal_columns(n_cal, n_chan) : 0;
    if (type == 4 && !cols)
        return KIN_LOWER_ECAL;
    for (int k = 0; k < 12; k++)
        if (!isfinite(corners[k]))
            return KIN_LOWER_EGEOM;
    const double *c1 = corners, *c2 = corners + 3, *c3 = corners + 6, *c4 = corners + 9;
    double a[3], b[3], R[9];
    double size = 0;
    for (int k = 0; k < 3; k++) {
        a[k] = c1[k] + c4[k] - c2[k] - c3[k];
        b[k] = c1[k] + c2[k] - c3[k] - c4[k];
        size = fmax(size, fabs(a[k]) + fabs(b[k]));
    }
    if (!(size > 0) || axes(a, b, 1e-6 * size, R))
        return KIN_LOWER_EGEOM;
    size_t finite = 0, peak = 0;
    double peak_abs = -1;
    for (size_t i = 0; i < n; i++) {
        double F[3] = {0, 0, 0};
        int ok = 1;
        for (size_t c = 0; c < n_chan && ok; c++)
            ok = isfinite(chan[c][i]);
        if (ok && type == 3) {
            F[0] = chan[0][i] + chan[1][i];
            F[1] = chan[2][i] + chan[3][i];
            F[2] = chan[4][i] + chan[5][i] + chan[6][i] + chan[7][i];
        } else if (ok && type == 4) {
            for (int r = 0; r < 3; r++)
                for (size_t c = 0; c < n_chan; c++)
                    F[r] += cal[(size_t)r * cols + c] * chan[c][i];
        } else if (ok) {
            F[0] = chan[0][i];
            F[1] = chan[1][i];
            F[2] = chan[2][i];
        }
        for (int r = 0; r < 3; r++)
            grf[3 * i + (size_t)r] = ok ? R[3 * r] * F[0] + R[3 * r + 1] * F[1] + R[3 * r + 2] * F[2] : NAN;
        if (ok && isfinite(grf[3 * i + 2])) {
            finite++;
            if (fabs(grf[3 * i + 2]) > peak_abs) {
                peak_abs = fabs(grf[3 * i + 2]);
                peak = i;
            }
        }
    }
    if (!finite)
        return KIN_LOWER_EEMPTY;
    if (grf[3 * peak + 2] < 0)
        for (size_t k = 0; k < 3 * n; k++)
            grf[k] = -grf[k];
    return KIN_LOWER_OK;
}

int kin_lower_grf_peaks(const double *grf, size_t n, double rate_hz, const double throw_dir[3],
                        int lead, kin_lower_peaks *out)
{
    double u[3], v[3];
    if (!grf || !out || n == 0 || !(rate_hz > 0) || !isfinite(rate_hz) || heading(throw_dir, u, v))
        return KIN_LOWER_EARG;
    const double sx = lead ? -1.0 : 1.0, sy = lead ? 1.0 : -1.0;
    kin_lower_peaks p = {-INFINITY, -INFINITY, -INFINITY, -INFINITY, -INFINITY, NAN, 0};
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        const double *F = grf + 3 * i;
        if (!finite3(F))
            continue;
        used++;
        p.x_max = fmax(p.x_max, sx * kin_vec3_dot(F, u));
        p.y_max = fmax(p.y_max, sy * kin_vec3_dot(F, v));
        p.z_max = fmax(p.z_max, F[2]);
        double m = sqrt(kin_vec3_dot(F, F));
        if (m > p.mag_max) {
            p.mag_max = m;
            p.at_mag = i;
            p.angle_at_mag = atan2(F[2], sx * kin_vec3_dot(F, u));
        }
        /* d|F|/dt: central inside a finite run, one-sided at its ends. */
        size_t a = i > 0 && finite3(F - 3) ? i - 1 : i;
        size_t b = i + 1 < n && finite3(F + 3) ? i + 1 : i;
        if (a != b) {
            const double *Fa = grf + 3 * a, *Fb = grf + 3 * b;
            double rfd = (sqrt(kin_vec3_dot(Fb, Fb)) - sqrt(kin_vec3_dot(Fa, Fa))) * rate_hz / (double)(b - a);
            p.rfd_max = fmax(p.rfd_max, rfd);
        }
    }
    if (!used)
        return KIN_LOWER_EEMPTY;
    if (!isfinite(p.rfd_max))
        p.rfd_max = NAN;
    *out = p;
    return KIN_LOWER_OK;
}
