/* segpose.c - segment frames from segment poses (segpose.h; MODEL.md 2). */
#include "segpose.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "kin/vec3.h"

static const char *const messages[KIN_SEGPOSE_NSTATUS] = {
    "success", "invalid argument", "missing pose value", "degenerate pose geometry", "unreadable pose map"};

const char *kin_segpose_strerror(int status)
{
    return status >= 0 && status < KIN_SEGPOSE_NSTATUS ? messages[status] : "unknown segment-pose status";
}

static const char *const seg_names[KIN_SEGPOSE_N] = {"trunk",     "pelvis",      "r_upper_arm", "r_forearm",
                                                "r_hand",    "l_upper_arm", "l_forearm",   "l_hand",
                                                "r_foot",    "r_toes",      "l_foot",      "l_toes"};
static const char *const theia[KIN_SEGPOSE_N] = {"torso_4X4",  "pelvis_4X4", "r_uarm_4X4", "r_larm_4X4",
                                            "r_hand_4X4", "l_uarm_4X4", "l_larm_4X4", "l_hand_4X4",
                                            "r_foot_4X4", "r_toes_4X4", "l_foot_4X4", "l_toes_4X4"};

const char *kin_segpose_segment_name(kin_segpose_segment s)
{
    return (int)s >= 0 && s < KIN_SEGPOSE_N ? seg_names[s] : NULL;
}

void kin_segpose_map_theia(kin_segpose_map *m, kin_segpose_axes axes)
{
    memset(m, 0, sizeof *m);
    for (int k = 0; k < KIN_SEGPOSE_N; k++)
        snprintf(m->label[k], sizeof m->label[k], "%s", theia[k]);
    m->axes = axes;
}

static void trim(const char **a, const char **b)
{
    while (*a < *b && (**a == ' ' || **a == '\t'))
        (*a)++;
    while (*b > *a && ((*b)[-1] == ' ' || (*b)[-1] == '\t'))
        (*b)--;
}

int kin_segpose_map_parse(const char *labels, const char *axes, kin_segpose_map *m, char *why, size_t n)
{
    if (!labels || !axes || !m)
        return KIN_SEGPOSE_EARG;
    kin_segpose_axes ax;
    if (!strcmp(axes, "model")) {
        ax = KIN_SEGPOSE_AXES_MODEL;
    } else if (!strcmp(axes, "xright_yanterior_zproximal")) {
        ax = KIN_SEGPOSE_AXES_XRIGHT_YANT_ZPROX;
    } else {
        if (why)
            snprintf(why, n, "pose_axes \"%s\" is neither model nor xright_yanterior_zproximal", axes);
        return KIN_SEGPOSE_EMAP;
    }
    if (!strcmp(labels, "theia")) {
        kin_segpose_map_theia(m, ax);
        return KIN_SEGPOSE_OK;
    }
    memset(m, 0, sizeof *m);
    m->axes = ax;
    const char *p = labels;
    while (*p) {
        const char *e = strchr(p, ';');
        if (!e)
            e = p + strlen(p);
        const char *eq = memchr(p, '=', (size_t)(e - p));
        const char *a = p, *b = eq ? eq : e;
        trim(&a, &b);
        if (a == b && !eq) {
            p = *e ? e + 1 : e;
            continue;
        }
        int seg = -1;
        for (int k = 0; k < KIN_SEGPOSE_N; k++)
            if ((size_t)(b - a) == strlen(seg_names[k]) && !strncmp(a, seg_names[k], (size_t)(b - a)))
                seg = k;
        const char *la = eq ? eq + 1 : e, *lb = e;
        trim(&la, &lb);
        if (seg < 0 || !eq || la == lb || lb - la > KIN_SEGPOSE_MAX_LABEL) {
            if (why)
                snprintf(why, n, "pose_labels entry \"%.*s\" is not segment=LABEL with a known segment",
                         (int)(e - p > 60 ? 60 : e - p), p);
            return KIN_SEGPOSE_EMAP;
        }
        snprintf(m->label[seg], sizeof m->label[seg], "%.*s", (int)(lb - la), la);
        p = *e ? e + 1 : e;
    }
    return KIN_SEGPOSE_OK;
}

int kin_segpose_frame(const double pose[12], kin_segpose_axes axes, kin_frames_frame *out)
{
    if (!pose || !out)
        return KIN_SEGPOSE_EARG;
    for (int k = 0; k < 12; k++)
        if (!isfinite(pose[k]))
            return KIN_SEGPOSE_ENAN;
    double x[3], y[3], z[3];
    for (int k = 0; k < 3; k++) {
        if (axes == KIN_SEGPOSE_AXES_XRIGHT_YANT_ZPROX) {
            x[k] = pose[3 + k];  /* anterior = the pose's y */
            y[k] = -pose[k];     /* left = minus the pose's x (right) */
        } else {
            x[k] = pose[k];
            y[k] = pose[3 + k];
        }
        z[k] = pose[6 + k];
        out->o[k] = pose[9 + k];
    }
    for (int r = 0; r < 3; r++) {
        out->R[3 * r] = x[r];
        out->R[3 * r + 1] = y[r];
        out->R[3 * r + 2] = z[r];
    }
    return KIN_SEGPOSE_OK;
}

void kin_segpose_points(const kin_frames_frame *f, double pts[12])
{
    for (int k = 0; k < 3; k++) {
        pts[k] = f->o[k];
        for (int a = 0; a < 3; a++)
            pts[3 * (a + 1) + k] = f->o[k] + f->R[3 * k + a];
    }
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* Frame from an origin, a long axis direction z and a lateral direction y (made orthogonal). */
static int frame_zy(const double o[3], const double zr[3], const double yr[3], double min_len, kin_frames_frame *f)
{
    double z[3], y[3], x[3];
    double nz = norm3(zr);
    if (!(nz > min_len))
        return KIN_SEGPOSE_EDEGEN;
    for (int k = 0; k < 3; k++)
        z[k] = zr[k] / nz;
    double d = yr[0] * z[0] + yr[1] * z[1] + yr[2] * z[2];
    for (int k = 0; k < 3; k++)
        y[k] = yr[k] - d * z[k];
    double ny = norm3(y);
    if (!(ny > min_len * 1e-3 && ny > 1e-6 * norm3(yr)))
        return KIN_SEGPOSE_EDEGEN;
    for (int k = 0; k < 3; k++)
        y[k] /= ny;
    kin_vec3_cross(y, z, x);
    for (int r = 0; r < 3; r++) {
        f->o[r] = o[r];
        f->R[3 * r] = x[r];
        f->R[3 * r + 1] = y[r];
        f->R[3 * r + 2] = z[r];
    }
    return KIN_SEGPOSE_OK;
}

int kin_segpose_from_points(const double pts[12], int mirrored, kin_frames_frame *f)
{
    if (!pts || !f)
        return KIN_SEGPOSE_EARG;
    for (int k = 0; k < 12; k++)
        if (!isfinite(pts[k]))
            return KIN_SEGPOSE_ENAN;
    double z[3], y[3];
    for (int k = 0; k < 3; k++) {
        z[k] = pts[9 + k] - pts[k];
        y[k] = (pts[6 + k] - pts[k]) * (mirrored ? -1.0 : 1.0);
    }
    return frame_zy(pts, z, y, 1e-3, f);
}

int kin_segpose_segments(const kin_frames_frame *trunk, const kin_frames_frame *upper_arm, const kin_frames_frame *forearm,
                         const kin_frames_frame *hand, double min_len, kin_frames_segments *seg)
{
    if (!trunk || !upper_arm || !forearm || !hand || !seg || !(min_len > 0))
        return KIN_SEGPOSE_EARG;
    seg->trunk = *trunk;
    seg->humerus = *upper_arm;
    seg->hand = *hand;
    memcpy(seg->ejc, forearm->o, sizeof seg->ejc);
    memcpy(seg->wjc, hand->o, sizeof seg->wjc);
    double z[3], yh[3] = {upper_arm->R[1], upper_arm->R[4], upper_arm->R[7]};
    for (int k = 0; k < 3; k++)
        z[k] = seg->ejc[k] - seg->wjc[k];
    return frame_zy(seg->ejc, z, yh, min_len, &seg->forearm);
}

int kin_segpose_lengths(const kin_frames_segments *seg, const unsigned char *valid, const double *pelvis, size_t n,
                        const kin_segpose_dims *d, double L[8])
{
    if (!seg || !valid || !d || !L)
        return KIN_SEGPOSE_EARG;
    double s1 = 0, s4 = 0, s5 = 0;
    size_t n1 = 0, nv = 0;
    for (size_t i = 0; i < n; i++) {
        if (!valid[i])
            continue;
        const kin_frames_segments *s = &seg[i];
        double gh[3], ew[3];
        for (int k = 0; k < 3; k++) {
            gh[k] = s->humerus.o[k] - s->ejc[k];
            ew[k] = s->ejc[k] - s->wjc[k];
        }
        s4 += norm3(gh);
        s5 += norm3(ew);
        nv++;
        if (pelvis && isfinite(pelvis[3 * i]) && isfinite(pelvis[3 * i + 1]) && isfinite(pelvis[3 * i + 2])) {
            double p = 0;
            for (int k = 0; k < 3; k++)
                p += (s->humerus.o[k] - pelvis[3 * i + (size_t)k]) * s->trunk.R[3 * k + 2];
            s1 += p;
            n1++;
        }
    }
    if (!nv)
        return KIN_SEGPOSE_EDEGEN;
    L[0] = n1 ? s1 / (double)n1 : d->trunk_length;
    L[1] = d->trunk_radius;
    L[2] = d->elbow_radius;
    L[3] = s4 / (double)nv;
    L[4] = s5 / (double)nv;
    L[5] = d->wrist_radius;
    L[6] = d->hand_length;
    L[7] = d->wrist_radius;
    return KIN_SEGPOSE_OK;
}
