/* cardan.c - Cardan decompositions with the clinical signs of MODEL.md section 3, their
 * forward functions, unwrapping and segment angular velocities.  The contract is in
 * cardan.h; the sign table and the sequences are MODEL.md 3 (trunk Y-X-Z in the heading
 * frame, GH X-Y-Z with axial rotation last, elbow hinge about y, wrist Y-X-Z). */
#include "kin/cardan.h"

#include <math.h>
#include <string.h>

static const char *const cardan_msg[KIN_CARDAN_NSTATUS] = {
    [KIN_CARDAN_OK] = "success",
    [KIN_CARDAN_EARG] = "invalid argument (NULL pointer, bad sequence, step or size)",
    [KIN_CARDAN_ENAN] = "non-finite input value",
    [KIN_CARDAN_ENOTROT] = "matrix is not a proper rotation",
    [KIN_CARDAN_EGIMBAL] = "gimbal lock: middle Cardan angle at +/-90 degrees",
    [KIN_CARDAN_EHEADING] = "throw direction has no horizontal component",
    [KIN_CARDAN_ESHORT] = "series too short for a derivative (need 3 frames)",
};

const char *kin_cardan_strerror(int status)
{
    if (status < 0 || status >= KIN_CARDAN_NSTATUS || !cardan_msg[status])
        return "unknown kin_cardan status";
    return cardan_msg[status];
}

/* C = A B for 3x3 row-major matrices; C may not alias A or B. */
static void mat_mul(const double A[9], const double B[9], double C[9])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            C[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
}

/* C = A^T B. */
static void mat_tmul(const double A[9], const double B[9], double C[9])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            C[3 * r + c] = A[r] * B[c] + A[3 + r] * B[3 + c] + A[6 + r] * B[6 + c];
}

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* A proper rotation: orthonormal columns and determinant +1, within the default tolerance.
 * Checked because a decomposition of a non-rotation returns plausible but meaningless
 * angles. */
static int check_rot(const double R[9])
{
    if (!all_finite(R, 9))
        return KIN_CARDAN_ENAN;
    double G[9];
    mat_tmul(R, R, G);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            if (fabs(G[3 * r + c] - (r == c ? 1.0 : 0.0)) > KIN_CARDAN_ROT_TOL_DEFAULT)
                return KIN_CARDAN_ENOTROT;
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                 R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (fabs(det - 1.0) > KIN_CARDAN_ROT_TOL_DEFAULT)
        return KIN_CARDAN_ENOTROT;
    return KIN_CARDAN_OK;
}

static void rot_x(double q, double R[9])
{
    double c = cos(q), s = sin(q);
    const double M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    memcpy(R, M, sizeof M);
}

static void rot_y(double q, double R[9])
{
    double c = cos(q), s = sin(q);
    const double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

static void rot_z(double q, double R[9])
{
    double c = cos(q), s = sin(q);
    const double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}

int kin_cardan_compose(int seq, const double q[3], double R[9])
{
    if (!q || !R || (seq != KIN_CARDAN_XYZ && seq != KIN_CARDAN_YXZ))
        return KIN_CARDAN_EARG;
    if (!all_finite(q, 3))
        return KIN_CARDAN_ENAN;
    double A[9], B[9], C[9], AB[9];
    if (seq == KIN_CARDAN_XYZ) {
        rot_x(q[0], A);
        rot_y(q[1], B);
    } else {
        rot_y(q[0], A);
        rot_x(q[1], B);
    }
    rot_z(q[2], C);
    mat_mul(A, B, AB);
    mat_mul(AB, C, R);
    return KIN_CARDAN_OK;
}

int kin_cardan_decompose(int seq, const double R[9], double lock_cos, double q[3])
{
    if (!R || !q || (seq != KIN_CARDAN_XYZ && seq != KIN_CARDAN_YXZ) || !(lock_cos >= 0.0))
        return KIN_CARDAN_EARG;
    int st = check_rot(R);
    if (st)
        return st;
    /* Each sequence leaves one entry equal to +/-sin q2 and two pairs that give q1 and q3
     * through cos q2; atan2 of the pair norm keeps q2 accurate near +/-90 deg. */
    double s2, c2;
    if (seq == KIN_CARDAN_XYZ) {
        /* Rx(a)Ry(b)Rz(c): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b,
         * R01 = -cos b sin c, R00 = cos b cos c. */
        s2 = R[2];
        c2 = hypot(R[5], R[8]);
        q[1] = atan2(s2, c2);
        if (c2 < lock_cos) {
            /* Locked: R = Rx(a) Ry(+/-90) Rz(c) depends on a +/- c only; take c = 0, where
             * R21 = sin a and R11 = cos a. */
            q[0] = atan2(R[7], R[4]);
            q[2] = 0.0;
            return KIN_CARDAN_EGIMBAL;
        }
        q[0] = atan2(-R[5], R[8]);
        q[2] = atan2(-R[1], R[0]);
    } else {
        /* Ry(a)Rx(b)Rz(c): R12 = -sin b, R02 = sin a cos b, R22 = cos a cos b,
         * R10 = cos b sin c, R11 = cos b cos c. */
        s2 = -R[5];
        c2 = hypot(R[2], R[8]);
        q[1] = atan2(s2, c2);
        if (c2 < lock_cos) {
            /* With c = 0: R00 = cos a, R20 = -sin a. */
            q[0] = atan2(-R[6], R[0]);
            q[2] = 0.0;
            return KIN_CARDAN_EGIMBAL;
        }
        q[0] = atan2(R[2], R[8]);
        q[2] = atan2(R[3], R[4]);
    }
    return KIN_CARDAN_OK;
}

int kin_cardan_heading(const double throw_dir[3], double H[9])
{
    if (!throw_dir || !H)
        return KIN_CARDAN_EARG;
    if (!all_finite(throw_dir, 3))
        return KIN_CARDAN_ENAN;
    double n = hypot(throw_dir[0], throw_dir[1]);
    double full = sqrt(n * n + throw_dir[2] * throw_dir[2]);
    /* A direction within about 0.06 deg of vertical, or of zero length, defines no
     * heading; the relative test keeps the unit of the vector irrelevant. */
    if (!(full > 0.0) || n < 1e-3 * full)
        return KIN_CARDAN_EHEADING;
    double cx = throw_dir[0] / n, cy = throw_dir[1] / n;
    const double M[9] = {cx, -cy, 0, cy, cx, 0, 0, 0, 1};
    memcpy(H, M, sizeof M);
    return KIN_CARDAN_OK;
}

int kin_cardan_trunk(const double R_T[9], const double throw_dir[3], double lock_cos,
                     double ang[3])
{
    if (!R_T || !throw_dir || !ang)
        return KIN_CARDAN_EARG;
    double H[9], Rel[9];
    int st = kin_cardan_heading(throw_dir, H);
    if (st)
        return st;
    st = check_rot(R_T);
    if (st)
        return st;
    mat_tmul(H, R_T, Rel);
    st = kin_cardan_decompose(KIN_CARDAN_YXZ, Rel, lock_cos, ang);
    if (st && st != KIN_CARDAN_EGIMBAL)
        return st;
    ang[1] = -ang[1];
    return st;
}

int kin_cardan_trunk_matrix(const double ang[3], const double throw_dir[3], double R_T[9])
{
    if (!ang || !throw_dir || !R_T)
        return KIN_CARDAN_EARG;
    double H[9], Rel[9];
    const double q[3] = {ang[0], -ang[1], ang[2]};
    int st = kin_cardan_heading(throw_dir, H);
    if (st)
        return st;
    st = kin_cardan_compose(KIN_CARDAN_YXZ, q, Rel);
    if (st)
        return st;
    mat_mul(H, Rel, R_T);
    return KIN_CARDAN_OK;
}

/* Decomposes parent^T child with the given sequence and negates the angles whose flag is
 * set, the clinical sign flips of MODEL.md 3. */
static int relative_angles(int seq, const double P[9], const double C[9], double lock_cos,
                           const int neg[3], double ang[3])
{
    if (!P || !C || !ang)
        return KIN_CARDAN_EARG;
    int st = check_rot(P);
    if (st)
        return st;
    st = check_rot(C);
    if (st)
        return st;
    double Rel[9];
    mat_tmul(P, C, Rel);
    st = kin_cardan_decompose(seq, Rel, lock_cos, ang);
    if (st && st != KIN_CARDAN_EGIMBAL)
        return st;
    for (int k = 0; k < 3; k++)
        if (neg[k])
            ang[k] = -ang[k];
    return st;
}

static int relative_matrix(int seq, const double P[9], const double ang[3], const int neg[3],
                           double C[9])
{
    if (!P || !ang || !C)
        return KIN_CARDAN_EARG;
    double q[3], Rel[9];
    for (int k = 0; k < 3; k++)
        q[k] = neg[k] ? -ang[k] : ang[k];
    int st = kin_cardan_compose(seq, q, Rel);
    if (st)
        return st;
    if (!all_finite(P, 9))
        return KIN_CARDAN_ENAN;
    mat_mul(P, Rel, C);
    return KIN_CARDAN_OK;
}

static const int gh_neg[3] = {1, 0, 0};
static const int wrist_neg[3] = {1, 0, 0};

int kin_cardan_gh(const double R_T[9], const double R_H[9], double lock_cos, double ang[3])
{
    return relative_angles(KIN_CARDAN_XYZ, R_T, R_H, lock_cos, gh_neg, ang);
}

int kin_cardan_gh_matrix(const double R_T[9], const double ang[3], double R_H[9])
{
    return relative_matrix(KIN_CARDAN_XYZ, R_T, ang, gh_neg, R_H);
}

int kin_cardan_wrist(const double R_F[9], const double R_W[9], double lock_cos, double ang[3])
{
    return relative_angles(KIN_CARDAN_YXZ, R_F, R_W, lock_cos, wrist_neg, ang);
}

int kin_cardan_wrist_matrix(const double R_F[9], const double ang[3], double R_W[9])
{
    return relative_matrix(KIN_CARDAN_YXZ, R_F, ang, wrist_neg, R_W);
}

int kin_cardan_elbow(const double R_H[9], const double R_F[9], double *flex,
                     double *out_of_plane)
{
    if (!R_H || !R_F || !flex)
        return KIN_CARDAN_EARG;
    int st = check_rot(R_H);
    if (st)
        return st;
    st = check_rot(R_F);
    if (st)
        return st;
    /* u = R_H^T z_f: the third column of R_F dotted with each column of R_H. */
    double u[3];
    for (int k = 0; k < 3; k++)
        u[k] = R_H[k] * R_F[2] + R_H[3 + k] * R_F[5] + R_H[6 + k] * R_F[8];
    *flex = atan2(-u[0], u[2]);
    if (out_of_plane)
        *out_of_plane = asin(fmax(-1.0, fmin(1.0, u[1])));
    /* A forearm along the hinge axis has no flexion angle (the elbow's lock). */
    if (hypot(u[0], u[2]) < KIN_CARDAN_LOCK_COS_DEFAULT)
        return KIN_CARDAN_EGIMBAL;
    return KIN_CARDAN_OK;
}

int kin_cardan_elbow_matrix(const double R_H[9], double flex, double R_F[9])
{
    if (!R_H || !R_F)
        return KIN_CARDAN_EARG;
    if (!isfinite(flex) || !all_finite(R_H, 9))
        return KIN_CARDAN_ENAN;
    double Y[9];
    rot_y(-flex, Y);
    mat_mul(R_H, Y, R_F);
    return KIN_CARDAN_OK;
}

int kin_cardan_unwrap(double *a, size_t n)
{
    if (!a && n > 0)
        return KIN_CARDAN_EARG;
    /* Spelled out so that the module needs no feature macro for M_PI. */
    const double two_pi = 6.283185307179586476925286766559;
    double offset = 0.0, last = 0.0;
    int have_last = 0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(a[i]))
            continue;
        double v = a[i] + offset;
        if (have_last) {
            double k = round((v - last) / two_pi);
            if (k != 0.0) {
                offset -= k * two_pi;
                v -= k * two_pi;
            }
        }
        a[i] = v;
        last = v;
        have_last = 1;
    }
    return KIN_CARDAN_OK;
}

int kin_cardan_omega(const double *R, size_t n, double h, double *omega_body,
                     double *omega_lab, size_t *n_nan)
{
    if (!R || !(h > 0.0) || !isfinite(h))
        return KIN_CARDAN_EARG;
    if (n < 3)
        return KIN_CARDAN_ESHORT;
    size_t nan_count = 0;
    for (size_t i = 0; i < n; i++) {
        const double *Ri = R + 9 * i;
#define OK_AT(j) ((j) < n && all_finite(R + 9 * (j), 9))
        double D[9];
        int have = 0;
        if (OK_AT(i)) {
            if (i > 0 && OK_AT(i - 1) && OK_AT(i + 1)) {
                for (int k = 0; k < 9; k++)
                    D[k] = (R[9 * (i + 1) + k] - R[9 * (i - 1) + k]) / (2.0 * h);
                have = 1;
            } else if (OK_AT(i + 1) && OK_AT(i + 2)) {
                for (int k = 0; k < 9; k++)
                    D[k] = (-3.0 * Ri[k] + 4.0 * R[9 * (i + 1) + k] - R[9 * (i + 2) + k]) /
                           (2.0 * h);
                have = 1;
            } else if (i >= 2 && OK_AT(i - 1) && OK_AT(i - 2)) {
                for (int k = 0; k < 9; k++)
                    D[k] = (3.0 * Ri[k] - 4.0 * R[9 * (i - 1) + k] + R[9 * (i - 2) + k]) /
                           (2.0 * h);
                have = 1;
            }
        }
#undef OK_AT
        double w[3];
        if (have) {
            double W[9];
            mat_tmul(Ri, D, W);
            /* The difference quotient is only nearly tangent; the skew part is the
             * first-order consistent angular velocity. */
            w[0] = 0.5 * (W[7] - W[5]);
            w[1] = 0.5 * (W[2] - W[6]);
            w[2] = 0.5 * (W[3] - W[1]);
        } else {
            w[0] = w[1] = w[2] = NAN;
            nan_count++;
        }
        if (omega_body)
            memcpy(omega_body + 3 * i, w, sizeof w);
        if (omega_lab) {
            for (int r = 0; r < 3; r++)
                omega_lab[3 * i + r] =
                    have ? Ri[3 * r] * w[0] + Ri[3 * r + 1] * w[1] + Ri[3 * r + 2] * w[2] : NAN;
        }
    }
    if (n_nan)
        *n_nan = nan_count;
    return KIN_CARDAN_OK;
}
