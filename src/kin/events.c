/* events.c - detection of FC, MER, BR and MIR from force plates, markers, ball markers,
 * C3D events and the GH axial angle (MODEL.md section 7); the rules, their precedence and
 * the MER/BR iteration are stated in events.h. */
#include "kin/events.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const kin_event_messages[KIN_EVENTS_ECOUNT] = {
    [KIN_EVENTS_OK] = "success",
    [KIN_EVENTS_EINVAL] = "invalid argument (NULL input, no frames, bad rate, or ball markers without hand end)",
    [KIN_EVENTS_EPARAM] = "event parameter negative, zero or not finite",
    [KIN_EVENTS_ESIZE] = "analog samples per frame is 0, or a C3D event frame lies outside the trial",
    [KIN_EVENTS_ENOFCSRC] = "no source for foot contact (no C3D event, no force plate, no foot markers)",
    [KIN_EVENTS_EFC] = "foot contact not found: the force or foot speed never met its threshold",
    [KIN_EVENTS_ENOGH] = "no glenohumeral axial rotation angles",
    [KIN_EVENTS_EMER] = "maximal external rotation not found: no valid angle in its window",
    [KIN_EVENTS_ENOBRSRC] = "no source for ball release (no ball markers, no C3D event, no wrist centre)",
    [KIN_EVENTS_EBRBASE] = "ball release baseline needs more valid frames before maximal external rotation",
    [KIN_EVENTS_EBR] = "ball release not found inside the trial",
    [KIN_EVENTS_ENOTCONV] = "maximal external rotation and ball release did not settle",
    [KIN_EVENTS_EORDER] = "ball release found before foot contact",
    [KIN_EVENTS_EMIR] = "maximal internal rotation not found in its window (no valid angle, or maximum at the trial's end)",
};

static const char *const kin_event_names[KIN_EVENTS_N] = {"FC", "MER", "BR", "MIR"};

static const char *const kin_event_methods[KIN_EVENTS_EVM_COUNT] = {
    [KIN_EVENTS_EVM_NONE] = "none",
    [KIN_EVENTS_EVM_FORCE_PLATE] = "force_plate",
    [KIN_EVENTS_EVM_C3D_EVENT] = "c3d_event",
    [KIN_EVENTS_EVM_MARKER_SPEED] = "marker_speed",
    [KIN_EVENTS_EVM_BALL_MARKERS] = "ball_markers",
    [KIN_EVENTS_EVM_WRIST_SPEED_LAG] = "wrist_speed_lag",
    [KIN_EVENTS_EVM_ANGLE_EXTREMUM] = "angle_extremum",
    [KIN_EVENTS_EVM_PLATE_10PCT_BW] = "force_plate_10pct_bw",
    [KIN_EVENTS_EVM_PLATE_100PCT_BW] = "force_plate_100pct_bw",
    [KIN_EVENTS_EVM_KNEE_HEIGHT] = "knee_marker_height",
    [KIN_EVENTS_EVM_ANKLE_HEIGHT] = "ankle_marker_height",
};

const char *kin_events_strerror(int status)
{
    if (status < 0 || status >= KIN_EVENTS_ECOUNT || !kin_event_messages[status])
        return "unknown event status";
    return kin_event_messages[status];
}

const char *kin_events_name(kin_events_id id)
{
    return (unsigned)id < KIN_EVENTS_N ? kin_event_names[id] : NULL;
}

const char *kin_events_method_name(kin_events_method m)
{
    return (unsigned)m < KIN_EVENTS_EVM_COUNT ? kin_event_methods[m] : NULL;
}

static void kin_events_set_found(kin_events_set *out, const kin_events_input *in, kin_events_id id,
                                size_t frame, kin_events_method m, int estimated)
{
    kin_events *e = &out->ev[id];
    e->found = 1;
    e->frame = frame;
    e->time_s = (double)frame / in->rate_hz;
    e->method = m;
    e->estimated = estimated;
}

static int kin_events_point_valid(const double *p, size_t i)
{
    return isfinite(p[3 * i]) && isfinite(p[3 * i + 1]) && isfinite(p[3 * i + 2]);
}

/* Speed of point track p at frame i by central differences (one-sided at the ends, and
 * where a neighbour is missing); NaN when it cannot be formed. */
static double kin_events_speed(const double *p, size_t n, double rate, size_t i)
{
    if (!kin_events_point_valid(p, i))
        return NAN;
    int lo = i > 0 && kin_events_point_valid(p, i - 1);
    int hi = i + 1 < n && kin_events_point_valid(p, i + 1);
    size_t a, b;
    double steps;
    if (lo && hi) {
        a = i - 1;
        b = i + 1;
        steps = 2.0;
    } else if (hi) {
        a = i;
        b = i + 1;
        steps = 1.0;
    } else if (lo) {
        a = i - 1;
        b = i;
        steps = 1.0;
    } else {
        return NAN;
    }
    double dx = p[3 * b] - p[3 * a], dy = p[3 * b + 1] - p[3 * a + 1],
           dz = p[3 * b + 2] - p[3 * a + 2];
    return sqrt(dx * dx + dy * dy + dz * dz) * rate / steps;
}

/* First frame of the extremum of x over [a, b] (sign +1: max, -1: min); 0 when none is
 * valid. */
static int kin_events_argext(const double *x, size_t a, size_t b, int sign, size_t *at)
{
    int found = 0;
    double best = 0.0;
    for (size_t i = a; i <= b; i++) {
        if (!isfinite(x[i]))
            continue;
        double v = sign * x[i];
        if (!found || v > best) {
            best = v;
            *at = i;
            found = 1;
        }
    }
    return found;
}

static int kin_events_find_fc(const kin_events_input *in, const kin_events_params *p, size_t *frame,
                             kin_events_method *m)
{
    size_t n = in->n_frames;
    if (in->has_c3d_foot_contact) {
        if (in->c3d_foot_contact_frame >= n)
            return KIN_EVENTS_ESIZE;
        *frame = in->c3d_foot_contact_frame;
        *m = KIN_EVENTS_EVM_C3D_EVENT;
        return KIN_EVENTS_OK;
    }
    if (in->plate_fz) {
        if (in->analog_per_frame == 0)
            return KIN_EVENTS_ESIZE;
        for (size_t k = 0; k < in->n_analog; k++) {
            if (fabs(in->plate_fz[k]) > p->fc_force_threshold_n) {
                size_t f = k / in->analog_per_frame;
                if (f >= n)
                    return KIN_EVENTS_EFC;
                *frame = f;
                *m = KIN_EVENTS_EVM_FORCE_PLATE;
                return KIN_EVENTS_OK;
            }
        }
        return KIN_EVENTS_EFC;
    }
    const double *foot[2] = {in->lead_heel, in->lead_toe};
    if (!foot[0] && !foot[1])
        return KIN_EVENTS_ENOFCSRC;
    /* Leg lift: the highest mean height of the foot markers (all given ones valid). */
    int have_lift = 0;
    size_t lift = 0;
    double top = 0.0;
    for (size_t i = 0; i < n; i++) {
        double z = 0.0;
        int cnt = 0, ok = 1;
        for (int k = 0; k < 2; k++) {
            if (!foot[k])
                continue;
            if (!kin_events_point_valid(foot[k], i)) {
                ok = 0;
                break;
            }
            z += foot[k][3 * i + 2];
            cnt++;
        }
        if (!ok)
            continue;
        z /= cnt;
        if (!have_lift || z > top) {
            top = z;
            lift = i;
            have_lift = 1;
        }
    }
    if (!have_lift)
        return KIN_EVENTS_EFC;
    int moving = 0;
    for (size_t i = lift + 1; i < n; i++) {
        int slow = 1, valid = 1;
        for (int k = 0; k < 2; k++) {
            if (!foot[k])
                continue;
            double v = kin_events_speed(foot[k], n, in->rate_hz, i);
            if (!isfinite(v)) {
                valid = 0;
                break;
            }
            if (v >= p->fc_foot_speed_threshold_mps)
                slow = 0;
        }
        if (!valid)
            continue;
        if (!slow) {
            moving = 1;
        } else if (moving) {
            *frame = i;
            *m = KIN_EVENTS_EVM_MARKER_SPEED;
            return KIN_EVENTS_OK;
        }
    }
    return KIN_EVENTS_EFC;
}

/* Distance from the centroid of the valid ball markers to the hand end at frame i. */
static double kin_events_ball_distance(const kin_events_input *in, size_t i)
{
    const double *balls[2] = {in->ball1, in->ball2};
    double c[3] = {0, 0, 0};
    int cnt = 0;
    for (int k = 0; k < 2; k++) {
        if (!balls[k] || !kin_events_point_valid(balls[k], i))
            continue;
        for (int j = 0; j < 3; j++)
            c[j] += balls[k][3 * i + j];
        cnt++;
    }
    if (!cnt || !kin_events_point_valid(in->hand_end, i))
        return NAN;
    double d2 = 0.0;
    for (int j = 0; j < 3; j++) {
        double d = c[j] / cnt - in->hand_end[3 * i + j];
        d2 += d * d;
    }
    return sqrt(d2);
}

static int kin_events_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* BR from the ball markers given a MER frame; buf has br_baseline_frames doubles. */
static int kin_events_ball_br(const kin_events_input *in, const kin_events_params *p, size_t mer,
                             double *buf, size_t *br)
{
    size_t m = p->br_baseline_frames;
    if (mer < m)
        return KIN_EVENTS_EBRBASE;
    size_t cnt = 0;
    for (size_t i = mer - m; i < mer; i++) {
        double d = kin_events_ball_distance(in, i);
        if (isfinite(d))
            buf[cnt++] = d;
    }
    if (cnt == 0 || 2 * cnt < m)
        return KIN_EVENTS_EBRBASE;
    qsort(buf, cnt, sizeof *buf, kin_events_cmp_double);
    double med = cnt % 2 ? buf[cnt / 2] : 0.5 * (buf[cnt / 2 - 1] + buf[cnt / 2]);
    for (size_t i = mer - m; i < in->n_frames; i++) {
        double d = kin_events_ball_distance(in, i);
        if (isfinite(d) && d > med + p->br_distance_threshold_m) {
            *br = i;
            return KIN_EVENTS_OK;
        }
    }
    return KIN_EVENTS_EBR;
}

static int kin_events_params_ok(const kin_events_params *p)
{
    return isfinite(p->fc_force_threshold_n) && p->fc_force_threshold_n > 0.0 &&
           isfinite(p->fc_foot_speed_threshold_mps) && p->fc_foot_speed_threshold_mps > 0.0 &&
           isfinite(p->mer_window_s) && p->mer_window_s > 0.0 && p->br_baseline_frames > 0 &&
           p->br_baseline_frames <= KIN_EVENTS_MAX_BASELINE &&
           isfinite(p->br_distance_threshold_m) && p->br_distance_threshold_m > 0.0 &&
           isfinite(p->br_wrist_lag_s) && p->br_wrist_lag_s >= 0.0 &&
           isfinite(p->mir_window_s) && p->mir_window_s > 0.0 && p->max_iterations > 0;
}

/* Number of frames in a duration (validated finite and >= 0), rounded, at most cap: a
 * window longer than the trial only needs to reach its end. */
static size_t kin_events_frames(double seconds, double rate, size_t cap)
{
    double f = round(seconds * rate);
    return f >= (double)cap ? cap : (size_t)f;
}

int kin_events_find(const kin_events_input *in, const kin_events_params *p, kin_events_set *out)
{
    if (!out)
        return KIN_EVENTS_EINVAL;
    memset(out, 0, sizeof *out);
    if (!in || !p || in->n_frames == 0 || !isfinite(in->rate_hz) || in->rate_hz <= 0.0)
        return KIN_EVENTS_EINVAL;
    int have_ball = in->ball1 || in->ball2;
    if (have_ball && !in->hand_end)
        return KIN_EVENTS_EINVAL;
    if (!kin_events_params_ok(p))
        return KIN_EVENTS_EPARAM;
    const size_t n = in->n_frames;
    const double rate = in->rate_hz;

    size_t fc = 0;
    kin_events_method m;
    int rc = kin_events_find_fc(in, p, &fc, &m);
    if (rc)
        return rc;
    kin_events_set_found(out, in, KIN_EVENTS_FC, fc, m, 0);

    if (!in->gh_axial)
        return KIN_EVENTS_ENOGH;
    const double *gh = in->gh_axial;
    size_t mer = 0, br = 0;
    if (have_ball) {
        double buf[KIN_EVENTS_MAX_BASELINE];
        size_t w = kin_events_frames(p->mer_window_s, rate, n);
        size_t end = w >= n - 1 - fc ? n - 1 : fc + w;
        if (!kin_events_argext(gh, fc, end, -1, &mer))
            return KIN_EVENTS_EMER;
        int settled = 0;
        for (size_t it = 1; it <= p->max_iterations; it++) {
            out->iterations = it;
            rc = kin_events_ball_br(in, p, mer, buf, &br);
            if (rc)
                break;
            size_t next = 0;
            if (br < fc) {
                rc = KIN_EVENTS_EORDER;
                break;
            }
            if (!kin_events_argext(gh, fc, br, -1, &next)) {
                rc = KIN_EVENTS_EMER;
                break;
            }
            if (next == mer) {
                settled = 1;
                break;
            }
            mer = next;
        }
        if (rc)
            return rc;
        if (!settled)
            return KIN_EVENTS_ENOTCONV;
        kin_events_set_found(out, in, KIN_EVENTS_BR, br, KIN_EVENTS_EVM_BALL_MARKERS, 0);
    } else {
        if (in->has_c3d_release) {
            if (in->c3d_release_frame >= n)
                return KIN_EVENTS_ESIZE;
            br = in->c3d_release_frame;
            kin_events_set_found(out, in, KIN_EVENTS_BR, br, KIN_EVENTS_EVM_C3D_EVENT, 0);
        } else if (in->wrist) {
            double best = -1.0;
            size_t peak = 0;
            for (size_t i = fc; i < n; i++) {
                double v = kin_events_speed(in->wrist, n, rate, i);
                if (isfinite(v) && v > best) {
                    best = v;
                    peak = i;
                }
            }
            size_t lag = kin_events_frames(p->br_wrist_lag_s, rate, n);
            if (best < 0.0 || lag >= n - peak)
                return KIN_EVENTS_EBR;
            br = peak + lag;
            kin_events_set_found(out, in, KIN_EVENTS_BR, br, KIN_EVENTS_EVM_WRIST_SPEED_LAG, 1);
        } else {
            return KIN_EVENTS_ENOBRSRC;
        }
        if (br < fc)
            return KIN_EVENTS_EORDER;
        if (!kin_events_argext(gh, fc, br, -1, &mer))
            return KIN_EVENTS_EMER;
    }
    kin_events_set_found(out, in, KIN_EVENTS_MER, mer, KIN_EVENTS_EVM_ANGLE_EXTREMUM, 0);

    size_t w = kin_events_frames(p->mir_window_s, rate, n), mir = 0;
    if (br + 1 >= n || w == 0)
        return KIN_EVENTS_EMIR;
    int clipped = w > n - 1 - br;
    size_t end = clipped ? n - 1 : br + w;
    if (!kin_events_argext(gh, br + 1, end, +1, &mir) || (clipped && mir == end))
        return KIN_EVENTS_EMIR;
    kin_events_set_found(out, in, KIN_EVENTS_MIR, mir, KIN_EVENTS_EVM_ANGLE_EXTREMUM, 0);
    return KIN_EVENTS_OK;
}

/* Case-insensitive: does s contain word w? */
/* ---- OBP's foot plant and peak knee height (events.h) ------------------------------------ */

static const char *const kin_foot_names[KIN_EVENTS_FOOT_N] = {"FP10", "FP100", "PKH"};

const char *kin_events_foot_event_name(kin_events_foot_event_id id)
{
    return (unsigned)id < KIN_EVENTS_FOOT_N ? kin_foot_names[id] : NULL;
}

static void kin_events_foot_set_found(kin_events_foot_set *out, kin_events_foot_event_id id, size_t frame, double rate,
                               kin_events_method m)
{
    kin_events *e = &out->ev[id];
    e->found = 1;
    e->frame = frame;
    e->time_s = (double)frame / rate;
    e->method = m;
    e->estimated = 0;
}

int kin_events_foot_events_find(const kin_events_foot_input *in, kin_events_foot_set *out)
{
    if (out)
        memset(out, 0, sizeof *out);
    if (!in || !out || in->n_frames == 0 || !(in->rate_hz > 0) || !isfinite(in->rate_hz))
        return KIN_EVENTS_EINVAL;
    if (in->plate_fz && in->n_analog > 0 && in->analog_per_frame == 0)
        return KIN_EVENTS_ESIZE;
    double bw = in->body_weight_n;
    if (in->plate_fz && bw > 0 && isfinite(bw)) {
        size_t k10 = in->n_analog;
        for (size_t k = 0; k < in->n_analog; k++)
            if (fabs(in->plate_fz[k]) >= 0.10 * bw) {
                k10 = k;
                break;
            }
        if (k10 < in->n_analog && k10 / in->analog_per_frame < in->n_frames) {
            kin_events_foot_set_found(out, KIN_EVENTS_FOOT_FP10, k10 / in->analog_per_frame, in->rate_hz,
                               KIN_EVENTS_EVM_PLATE_10PCT_BW);
            for (size_t k = k10; k < in->n_analog; k++)
                if (fabs(in->plate_fz[k]) >= bw) {
                    if (k / in->analog_per_frame < in->n_frames)
                        kin_events_foot_set_found(out, KIN_EVENTS_FOOT_FP100, k / in->analog_per_frame, in->rate_hz,
                                           KIN_EVENTS_EVM_PLATE_100PCT_BW);
                    break;
                }
        }
    }
    const double *mk = in->lead_knee ? in->lead_knee : in->lead_ankle;
    kin_events_method m = in->lead_knee ? KIN_EVENTS_EVM_KNEE_HEIGHT : KIN_EVENTS_EVM_ANKLE_HEIGHT;
    size_t last = in->pkh_last_frame < in->n_frames ? in->pkh_last_frame : in->n_frames - 1;
    if (mk) {
        size_t best = 0;
        int any = 0;
        for (size_t i = 0; i <= last; i++)
            if (kin_events_point_valid(mk, i) && (!any || mk[3 * i + 2] > mk[3 * best + 2])) {
                best = i;
                any = 1;
            }
        /* The first and last valid frames of the window bound it: a maximum there is an edge. */
        size_t first_valid = 0, last_valid = 0;
        int seen = 0;
        for (size_t i = 0; i <= last; i++)
            if (kin_events_point_valid(mk, i)) {
                if (!seen)
                    first_valid = i;
                last_valid = i;
                seen = 1;
            }
        if (any && best != first_valid && best != last_valid)
            kin_events_foot_set_found(out, KIN_EVENTS_FOOT_PKH, best, in->rate_hz, m);
    }
    return KIN_EVENTS_OK;
}

static int kin_events_contains(const char *s, const char *w)
{
    size_t lw = strlen(w);
    for (; *s; s++) {
        size_t k = 0;
        while (k < lw && s[k] && tolower((unsigned char)s[k]) == tolower((unsigned char)w[k]))
            k++;
        if (k == lw)
            return 1;
    }
    return lw == 0;
}

static int kin_events_equals(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

int kin_events_c3d_label(const char *label, const char *context, const char *lead_side,
                        kin_events_c3d_label_kind *kind)
{
    if (!label || !lead_side || !kind)
        return KIN_EVENTS_EINVAL;
    *kind = KIN_EVENTS_C3D_LABEL_OTHER;
    if (kin_events_contains(label, "release")) {
        *kind = KIN_EVENTS_C3D_LABEL_RELEASE;
        return KIN_EVENTS_OK;
    }
    int contact = kin_events_contains(label, "foot strike") || kin_events_contains(label, "foot contact") ||
                  kin_events_contains(label, "foot_strike") || kin_events_contains(label, "foot_contact") ||
                  kin_events_equals(label, "FS") || kin_events_equals(label, "FC");
    if (!contact || !*lead_side)
        return KIN_EVENTS_OK;
    int side;
    if (context && *context && !kin_events_equals(context, "General"))
        side = kin_events_equals(context, lead_side);
    else
        side = kin_events_contains(label, lead_side);
    if (side)
        *kind = KIN_EVENTS_C3D_LABEL_FOOT_CONTACT;
    return KIN_EVENTS_OK;
}
