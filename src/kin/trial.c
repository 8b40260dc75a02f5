/* trial.c - the kinematics of one trial on plain arrays (trial.h; MODEL.md 1-3, 6, 7).
 *
 * The work copy of a trial (kin_trial_job) holds the input's scalars, filtered copies of its
 * trajectories and the results as they are built; kin_trial_compute hands the results over
 * to the caller's kin_trial_result at the end. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kin/trial.h"
#include "kin/cardan.h"
#include "kin/cycle.h"
#include "kin/deriv.h"
#include "kin/filter.h"
#include "kin/frames.h"

#define KIN_NQ KIN_TRIAL_NQ
#define KIN_NANG KIN_TRIAL_NANG
#define KIN_NSEG KIN_TRIAL_NSEG

static const char *const marker_names[KIN_TRIAL_TM_COUNT] = {"C7",   "T10",  "CLAV", "STRN", "RSAA", "RSAC",
                                                       "RSPC", "RELB", "REMP", "RWRA", "RWRB", "RFIN",
                                                       "LHEE", "LTOE", "BALL1", "BALL2",
                                                       "LKNE", "LANK", "RANK", "LASI", "RASI", "LPSI", "RPSI",
                                                       "LTHI", "LTIB", "RTHI", "RKNE", "RTIB", "RHEE", "RTOE", "LFHD",
                                                       "RFHD", "LBHD", "RBHD", "LSHO", "LELB", "LWRA", "LWRB", "LFIN"};

const char *kin_trial_marker_name(int m)
{
    return m >= 0 && m < KIN_TRIAL_TM_COUNT ? marker_names[m] : NULL;
}

/* The landmarks and frames of MODEL.md 2 and the markers each needs, for the message of a
 * trial that lacks some.  RSAA and RSPC, the rest of the shoulder cluster, are not required:
 * without them the GHJC is the offset of MODEL.md 2 and the trial says so. */
static const struct {
    const char *what;
    int marker[4];  /* KIN_TM_ indices, -1 past the last */
} marker_needs[] = {
    {"trunk frame T", {KIN_TRIAL_TM_C7, KIN_TRIAL_TM_T10, KIN_TRIAL_TM_CLAV, KIN_TRIAL_TM_STRN}},
    {"GHJC offset from the acromion", {KIN_TRIAL_TM_RSAC, -1, -1, -1}},
    {"elbow centre EJC and humerus frame H", {KIN_TRIAL_TM_RELB, KIN_TRIAL_TM_REMP, -1, -1}},
    {"wrist centre WJC and forearm frame F", {KIN_TRIAL_TM_RWRA, KIN_TRIAL_TM_RWRB, -1, -1}},
    {"hand frame W", {KIN_TRIAL_TM_RWRA, KIN_TRIAL_TM_RWRB, KIN_TRIAL_TM_RFIN, -1}},
};

int kin_trial_missing(const double *const mk[KIN_TRIAL_TM_COUNT], const char *source, char *why, size_t nwhy)
{
    char missing[128] = "", needs[360] = "";
    for (int m = 0; m < KIN_TRIAL_NREQ; m++)
        if (!mk[m] && m != KIN_TRIAL_TM_RSAA && m != KIN_TRIAL_TM_RSPC) {
            size_t len = strlen(missing);
            snprintf(missing + len, sizeof missing - len, "%s%s", len ? ", " : "", marker_names[m]);
        }
    for (size_t g = 0; missing[0] && g < sizeof marker_needs / sizeof marker_needs[0]; g++) {
        int lacks = 0;
        char list[64] = "";
        for (int k = 0; k < 4 && marker_needs[g].marker[k] >= 0; k++) {
            int m = marker_needs[g].marker[k];
            lacks |= !mk[m];
            size_t len = strlen(list);
            snprintf(list + len, sizeof list - len, "%s%s", len ? " " : "", marker_names[m]);
        }
        size_t len = strlen(needs);
        if (lacks)
            snprintf(needs + len, sizeof needs - len, "%s no %s (from %s)", len ? "," : ":", marker_needs[g].what, list);
    }
    if (!missing[0])
        return 0;
    snprintf(why, nwhy, "missing marker(s) %s (%s)%s", missing, source, needs);
    return 1;
}

void kin_trial_pose_points(const float *samples, size_t n, kin_segpose_axes axes, int origin_only, double *out)
{
    for (size_t i = 0; i < n; i++) {
        double pose[12];
        for (int v = 0; v < 12; v++)
            pose[v] = samples[13 * i + (size_t)v];
        kin_frames_frame fr;
        int ok = samples[13 * i + 12] >= 0 && kin_segpose_frame(pose, axes, &fr) == 0;
        if (!origin_only) {
            if (ok)
                kin_segpose_points(&fr, &out[12 * i]);
            else
                for (int v = 0; v < 12; v++)
                    out[12 * i + (size_t)v] = NAN;
        } else {
            for (int v = 0; v < 3; v++)
                out[3 * i + (size_t)v] = ok ? pose[9 + v] : NAN;
        }
    }
}

int kin_trial_poses(const kin_segpose_map *m, int left, size_t n, const char *const *label,
                    const float *const *samples, size_t nrows, double *pose[KIN_TRIAL_NSEG], double **pelvis,
                    double **heel, double **toe)
{
    const int arm = left ? KIN_SEGPOSE_L_UPPER_ARM : KIN_SEGPOSE_R_UPPER_ARM;
    const int foot = left ? KIN_SEGPOSE_R_FOOT : KIN_SEGPOSE_L_FOOT;
    enum { NSLOT = KIN_TRIAL_NSEG + 3 }; /* the four segments, pelvis, lead foot, lead toes (origins) */
    const int slot_seg[NSLOT] = {KIN_SEGPOSE_TRUNK, arm, arm + 1, arm + 2, KIN_SEGPOSE_PELVIS, foot, foot + 1};
    double *got[NSLOT] = {0};
    int rc = 0;
    for (size_t r = 0; !rc && r < nrows; r++) {
        if (!label[r] || !samples[r])
            continue;
        for (int k = 0; k < NSLOT; k++) {
            if (got[k] || !m->label[slot_seg[k]][0] || strcmp(label[r], m->label[slot_seg[k]]))
                continue;
            size_t stride = k < KIN_TRIAL_NSEG ? 12 : 3;
            if (!(got[k] = malloc((n ? n : 1) * stride * sizeof(double)))) {
                rc = -1;
                break;
            }
            kin_trial_pose_points(samples[r], n, m->axes, k >= KIN_TRIAL_NSEG, got[k]);
        }
    }
    for (int k = 0; !rc && k < KIN_TRIAL_NSEG; k++)
        if (!got[k])
            rc = 1;
    if (rc) {
        for (int k = 0; k < NSLOT; k++)
            free(got[k]);
        return rc;
    }
    for (int k = 0; k < KIN_TRIAL_NSEG; k++)
        pose[k] = got[k];
    *pelvis = got[KIN_TRIAL_NSEG];
    double **stand_in[2] = {heel, toe};
    for (int f = 0; f < 2; f++) {
        if (!*stand_in[f]) {
            *stand_in[f] = got[KIN_TRIAL_NSEG + 1 + f];
            got[KIN_TRIAL_NSEG + 1 + f] = NULL;
        }
        free(got[KIN_TRIAL_NSEG + 1 + f]);
    }
    return 0;
}

void kin_trial_throw_dir(const char *d, int left, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    int axis = d[0] && d[1] == 'Y' ? 1 : 0;
    out[axis] = d[0] == '-' ? -1.0 : 1.0;
    if (left)
        out[1] = -out[1];
}

int kin_trial_lead_plate(const double *const *fz, const size_t *n, size_t nplates, double threshold)
{
    int pick = -1;
    size_t best = 0;
    for (size_t k = 0; k < nplates; k++) {
        if (!fz[k])
            continue;
        size_t onset = 0;
        int crosses = 0;
        for (size_t s = 0; s < n[k]; s++)
            if (fabs(fz[k][s]) > threshold) {
                onset = s;
                crosses = 1;
                break;
            }
        if (pick < 0 || (crosses && onset >= best)) {
            pick = (int)k;
            best = crosses ? onset : 0;
        }
    }
    return pick;
}

void kin_trial_foot_plates(const double *const *grf, const size_t *n, size_t nplates, double threshold, int pick[2])
{
    int lead = -1, rear = -1;
    size_t onset[2] = {0, 0}, n_lead = 0;
    for (size_t k = 0; k < nplates; k++) {
        if (!grf[k])
            continue;
        size_t first = n[k];
        for (size_t s = 0; s < n[k] && first == n[k]; s++)
            if (grf[k][3 * s + 2] > threshold)
                first = s;
        if (first < n[k] && (lead < 0 || first >= onset[0])) {
            if (lead >= 0 && (rear < 0 || onset[0] < onset[1])) {
                rear = lead;
                onset[1] = onset[0];
            }
            lead = (int)k;
            onset[0] = first;
            n_lead = n[k];
        } else if (first < n[k] && n[k] == n_lead && (rear < 0 || first < onset[1])) {
            rear = (int)k;
            onset[1] = first;
        }
    }
    if (rear >= 0 && (n_lead == 0 || n[rear] != n_lead))
        rear = -1;
    pick[0] = lead;
    pick[1] = rear;
}

/* ---- the work copy of one trial ---------------------------------------------------------- */

typedef struct kin_trial_job {
    /* inputs: scalars copied, trajectories copied to be mirrored, filled and filtered */
    size_t n;
    double rate;
    int is_pitch;
    int left;
    double throw_dir[3];
    double *mk[KIN_TRIAL_TM_COUNT];
    double *raw[KIN_TRIAL_TM_COUNT]; /* the unfiltered (mirrored) landmark markers, or NULL */
    int has_fc_event, has_release;
    size_t fc_event_frame, release_frame;
    int no_cluster;
    const double *fz;
    size_t n_analog, analog_per_frame;
    double mass_kg, height_m;
    double *grf[2];
    size_t n_grf;
    double analog_rate;
    const kin_trial_ghjc *ghjc;
    const kin_trial_params *p;
    double *pose[KIN_NSEG];
    double *pelvis;

    /* results */
    int failed;
    char reason[512];
    int events_ok;
    char events_reason[300];
    kin_gapfill_stats gaps;
    size_t frames_invalid;
    double L[8];
    double *q, *qd, *qdd, *omega;
    double *ghjc_path;
    double ghjc_trunk[3];
    unsigned char *valid;
    kin_events_set ev;
    double pct[KIN_EVENTS_N];
    double *cycle;
    double peak_ir, peak_elbow_ext;
    kin_events_foot_set foot;
    double foot_pct[KIN_EVENTS_FOOT_N];
    int has_lower;
    kin_trial_lower lb;
    int has_landmarks;
    double rsac[3], clav[3], rsaa[3];
    char landmark_note[200];
} kin_trial_job;

static void job_free(kin_trial_job *j)
{
    for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++) {
        free(j->mk[m]);
        free(j->raw[m]);
    }
    free(j->grf[0]);
    free(j->grf[1]);
    free(j->q);
    free(j->qd);
    free(j->qdd);
    free(j->omega);
    free(j->ghjc_path);
    free(j->valid);
    free(j->cycle);
    for (int s = 0; s < KIN_NSEG; s++)
        free(j->pose[s]);
    free(j->pelvis);
}

/* Marks the trial failed with a one-line reason; returns -1. */
static int job_fail(kin_trial_job *j, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int job_fail(kin_trial_job *j, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    j->failed = 1;
    vsnprintf(j->reason, sizeof j->reason, fmt, ap);
    va_end(ap);
    return -1;
}

static double *copy_of(const double *v, size_t count)
{
    if (!v)
        return NULL;
    double *c = malloc((count ? count : 1) * sizeof *c);
    if (c)
        memcpy(c, v, count * sizeof *c);
    return c;
}

static void get3(const double *a, size_t i, double o[3])
{
    if (!a) {
        o[0] = o[1] = o[2] = NAN;
        return;
    }
    o[0] = a[3 * i];
    o[1] = a[3 * i + 1];
    o[2] = a[3 * i + 2];
}

static void fill_markers(const kin_trial_job *j, size_t i, kin_frames_markers *m)
{
    get3(j->mk[KIN_TRIAL_TM_C7], i, m->c7);
    get3(j->mk[KIN_TRIAL_TM_T10], i, m->t10);
    get3(j->mk[KIN_TRIAL_TM_CLAV], i, m->clav);
    get3(j->mk[KIN_TRIAL_TM_STRN], i, m->strn);
    get3(j->mk[KIN_TRIAL_TM_RSAA], i, m->rsaa);
    get3(j->mk[KIN_TRIAL_TM_RSAC], i, m->rsac);
    get3(j->mk[KIN_TRIAL_TM_RSPC], i, m->rspc);
    get3(j->mk[KIN_TRIAL_TM_RELB], i, m->relb);
    get3(j->mk[KIN_TRIAL_TM_REMP], i, m->remp);
    get3(j->mk[KIN_TRIAL_TM_RWRA], i, m->rwra);
    get3(j->mk[KIN_TRIAL_TM_RWRB], i, m->rwrb);
    get3(j->mk[KIN_TRIAL_TM_RFIN], i, m->rfin);
}

/* A thread's workspaces: the filter designed for the last rate seen (designing one costs
 * more than filtering a trial) and the smoothing-spline workspace. */
struct kin_trial_ws {
    kin_filter *filt;
    double filt_rate;
    kin_deriv_ws *deriv;
    size_t deriv_n;
};

int kin_trial_ws_alloc(kin_trial_ws **out)
{
    *out = calloc(1, sizeof **out);
    return *out ? 0 : -1;
}

void kin_trial_ws_free(kin_trial_ws *w)
{
    if (!w)
        return;
    kin_filter_free(w->filt);
    kin_deriv_ws_free(w->deriv);
    free(w);
}

/* Checks raw data for absurd jumps, mirrors, fills gaps and filters every marker present.
 * Used for computed trials and for the GHJC fit trial alike. */
static int prepare_markers(kin_trial_job *j, kin_trial_ws *ws, char *why, size_t nwhy)
{
    const kin_trial_params *p = j->p;
    const double jump2 = p->jump_max_m * p->jump_max_m;
    for (int m = 0; m < KIN_TRIAL_TM_BALL1; m++) {
        const double *x = j->mk[m];
        if (!x)
            continue;
        size_t last = (size_t)-1;
        for (size_t i = 0; i < j->n; i++) {
            if (isnan(x[3 * i]))
                continue;
            if (last != (size_t)-1 && last + 1 == i) {
                double dx = x[3 * i] - x[3 * last], dy = x[3 * i + 1] - x[3 * last + 1], dz = x[3 * i + 2] - x[3 * last + 2];
                double d2 = dx * dx + dy * dy + dz * dz;
                if (d2 > jump2) {
                    double d = sqrt(d2);
                    snprintf(why, nwhy, "absurd data: marker %s jumps %.3f m between frames %zu and %zu "
                             "(marker_jump_max_m = %g)", marker_names[m], d, last, i, p->jump_max_m);
                    return -1;
                }
            }
            last = i;
        }
    }
    int rc = 0;
    if (!ws->filt || ws->filt_rate != j->rate) {
        kin_filter_free(ws->filt);
        ws->filt = NULL;
        rc = kin_filter_alloc(&ws->filt, (size_t)p->filter_order / 2, p->cutoff_hz, j->rate, KIN_FILTER_CUTOFF_ZERO_LAG);
        if (rc) {
            snprintf(why, nwhy, "filter (cutoff %g Hz at %g Hz): %s", p->cutoff_hz, j->rate, kin_filter_strerror(rc));
            return -1;
        }
        ws->filt_rate = j->rate;
    }
    /* Every marker gap-filled first, then all filtered in one call, which filters markers
     * with the same valid frames side by side (the same bits as one at a time); a gap fill
     * that fails stops there, as it did before the markers after it were filtered. */
    kin_filter *f = ws->filt;
    unsigned char *valid = malloc(j->n * KIN_TRIAL_TM_COUNT);
    if (!valid) {
        snprintf(why, nwhy, "out of memory");
        return -1;
    }
    double *fx[KIN_TRIAL_TM_COUNT];
    unsigned char *fv[KIN_TRIAL_TM_COUNT];
    int fm[KIN_TRIAL_TM_COUNT];
    size_t nf = 0;
    int gap_rc = 0, gap_m = 0;
    for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++) {
        double *x = j->mk[m];
        if (!x)
            continue;
        unsigned char *v = valid + nf * j->n;
        if (j->left)
            kin_frames_mirror_points(x, j->n);
        for (size_t i = 0; i < j->n; i++)
            v[i] = !isnan(x[3 * i]);
        kin_gapfill_stats gs;
        gap_rc = kin_gapfill_fill_xyz(x, v, j->n, p->max_gap, &gs);
        if (gap_rc) {
            gap_m = m;
            break;
        }
        if (m < KIN_TRIAL_TM_BALL1) {
            j->gaps.gaps_filled += gs.gaps_filled;
            j->gaps.frames_filled += gs.frames_filled;
            j->gaps.gaps_left += gs.gaps_left;
            j->gaps.frames_left += gs.frames_left;
        }
        fx[nf] = x;
        fv[nf] = v;
        fm[nf++] = m;
    }
    if (nf && (rc = kin_filter_run_xyz_many(f, fx, fv, nf, j->n, NULL)))
        snprintf(why, nwhy, "filter of %s: %s", marker_names[fm[0]], kin_filter_strerror(rc));
    else if ((rc = gap_rc))
        snprintf(why, nwhy, "gap fill of %s: %s", marker_names[gap_m], kin_gapfill_strerror(rc));
    free(valid);
    return rc ? -1 : 0;
}

static int place_ghjc(const kin_trial_job *j, const kin_frames_markers *m, const double ejc[3], const kin_frames_frame *trunk,
                      double ghjc[3])
{
    if (j->ghjc && j->ghjc->functional && !j->no_cluster) {
        kin_frames_frame cl;
        if (kin_ghjc_cluster_frame(m->rsaa, m->rsac, m->rspc, NULL, &cl))
            return -1;
        return kin_ghjc_place(&cl, j->ghjc->centre, ghjc) ? -1 : 0;
    }
    const double z[3] = {trunk->R[2], trunk->R[5], trunk->R[8]};
    return kin_ghjc_offset(m->rsac, ejc, z, j->p->ghjc_offset_factor, ghjc) ? -1 : 0;
}

static double *column(const double *a, size_t stride, size_t c, size_t n, double *out)
{
    for (size_t i = 0; i < n; i++)
        out[i] = a[i * stride + c];
    return out;
}

static void events_and_cycle(kin_trial_job *j, const double *hand_end, const double *wjc, double *tmp)
{
    const kin_trial_params *p = j->p;
    size_t n = j->n;
    kin_events_input in = {.n_frames = n, .rate_hz = j->rate};
    in.has_c3d_foot_contact = j->has_fc_event;
    in.c3d_foot_contact_frame = j->fc_event_frame;
    in.plate_fz = j->fz;
    in.n_analog = j->fz ? j->n_analog : 0;
    in.analog_per_frame = j->analog_per_frame;
    in.lead_heel = j->mk[KIN_TRIAL_TM_LHEE];
    in.lead_toe = j->mk[KIN_TRIAL_TM_LTOE];
    double *gh = column(j->q, KIN_NQ, 8, n, tmp);
    in.gh_axial = gh;
    in.ball1 = j->mk[KIN_TRIAL_TM_BALL1];
    in.ball2 = j->mk[KIN_TRIAL_TM_BALL2];
    in.hand_end = (in.ball1 || in.ball2) ? hand_end : NULL;
    in.has_c3d_release = j->has_release;
    in.c3d_release_frame = j->release_frame;
    in.wrist = wjc;
    int rc = kin_events_find(&in, &p->ev, &j->ev);
    if (rc) {
        const char *which = "FC";
        for (int e = 0; e < KIN_EVENTS_N; e++)
            if (!j->ev.ev[e].found) {
                which = kin_events_name((kin_events_id)e);
                break;
            }
        snprintf(j->events_reason, sizeof j->events_reason, "%s not found: %s", which, kin_events_strerror(rc));
        return;
    }
    kin_cycle_events ce = {j->ev.ev[KIN_EVENTS_FC].frame, j->ev.ev[KIN_EVENTS_MER].frame,
                           j->ev.ev[KIN_EVENTS_BR].frame, j->ev.ev[KIN_EVENTS_MIR].frame};
    double pm, pb;
    rc = kin_cycle_event_pct(&ce, &pm, &pb);
    if (rc) {
        snprintf(j->events_reason, sizeof j->events_reason, "events out of order: %s", kin_cycle_strerror(rc));
        return;
    }
    if (p->landmark) {
        pm = p->landmark_mer_pct;
        pb = p->landmark_br_pct;
    }
    j->pct[KIN_EVENTS_FC] = 0;
    j->pct[KIN_EVENTS_MER] = pm;
    j->pct[KIN_EVENTS_BR] = pb;
    j->pct[KIN_EVENTS_MIR] = 100;
    size_t np = p->cycle_points;
    j->cycle = malloc(np * 2 * KIN_NANG * sizeof *j->cycle);
    double *out = malloc(np * sizeof *out);
    kin_cycle_ws *cws = kin_cycle_ws_alloc(); /* one spline factorisation for the 20 curves */
    if (!j->cycle || !out || !cws) {
        free(out);
        kin_cycle_ws_free(cws);
        snprintf(j->events_reason, sizeof j->events_reason, "out of memory for the pitch cycle");
        return;
    }
    for (int s = 0; s < 2 * KIN_NANG; s++) {
        const double *src = s < KIN_NANG ? j->q : j->qd;
        double *x = column(src, KIN_NQ, 3 + (size_t)(s % KIN_NANG), n, tmp);
        rc = p->landmark ? kin_cycle_register_ws(cws, x, n, &ce, pm, pb, out, np)
                         : kin_cycle_normalise_ws(cws, x, n, &ce, out, np);
        if (rc) {
            free(out);
            kin_cycle_ws_free(cws);
            snprintf(j->events_reason, sizeof j->events_reason, "pitch cycle: %s", kin_cycle_strerror(rc));
            return;
        }
        for (size_t k = 0; k < np; k++)
            j->cycle[k * 2 * KIN_NANG + (size_t)s] = out[k];
    }
    free(out);
    kin_cycle_ws_free(cws);
    j->peak_ir = j->peak_elbow_ext = NAN;
    for (size_t i = ce.fc; i <= ce.mir; i++) {
        double ir = j->qd[i * KIN_NQ + 8], ext = -j->qd[i * KIN_NQ + 9];
        if (isfinite(ir) && !(ir <= j->peak_ir))
            j->peak_ir = ir;
        if (isfinite(ext) && !(ext <= j->peak_elbow_ext))
            j->peak_elbow_ext = ext;
    }
    j->events_ok = 1;
}

/* ---- markerless trials: segment frames from poses (kin/segpose.h) ------------------------- */

/* Mirrors (left-handers), gap-fills and filters the pose points like marker trajectories;
 * prepare_markers has designed the filter for this rate. */
static int prepare_poses(kin_trial_job *j, kin_trial_ws *ws, char *why, size_t nwhy)
{
    const kin_trial_params *p = j->p;
    size_t n = j->n;
    double *x = malloc(n * 3 * sizeof *x);
    unsigned char *valid = malloc(n);
    int rc = 0;
    if (!x || !valid) {
        snprintf(why, nwhy, "out of memory");
        rc = -1;
    }
    for (int s = 0; !rc && s <= KIN_NSEG; s++) {
        double *src = s < KIN_NSEG ? j->pose[s] : j->pelvis;
        size_t stride = s < KIN_NSEG ? 12 : 3, npts = s < KIN_NSEG ? 4 : 1;
        for (size_t k = 0; src && !rc && k < npts; k++) {
            for (size_t i = 0; i < n; i++)
                for (int a = 0; a < 3; a++)
                    x[3 * i + (size_t)a] = src[i * stride + 3 * k + (size_t)a];
            if (j->left)
                kin_frames_mirror_points(x, n);
            for (size_t i = 0; i < n; i++)
                valid[i] = !isnan(x[3 * i]);
            kin_gapfill_stats gs;
            int e = kin_gapfill_fill_xyz(x, valid, n, p->max_gap, &gs);
            if (!e)
                e = kin_filter_run_xyz(ws->filt, x, valid, n, NULL);
            if (e) {
                snprintf(why, nwhy, "smoothing the segment poses: %s", kin_filter_strerror(e));
                rc = -1;
            }
            for (size_t i = 0; i < n; i++)
                for (int a = 0; a < 3; a++)
                    src[i * stride + 3 * k + (size_t)a] = x[3 * i + (size_t)a];
        }
    }
    free(x);
    free(valid);
    return rc;
}

/* kin_frames_build's segments of a frame whose trunk frame and joint centres are found
 * already (by the same functions on the same markers, so the same bits): only the arm's
 * frames are left to build. */
static int build_segments(const kin_frames_markers *m, const kin_frames_frame *trunk, const double ejc[3],
                          const double wjc[3], const double ghjc[3], const kin_frames_tol *tol, kin_frames_segments *out)
{
    out->trunk = *trunk;
    memcpy(out->ejc, ejc, sizeof out->ejc);
    memcpy(out->wjc, wjc, sizeof out->wjc);
    int st = kin_frames_humerus(ghjc, out->ejc, m->relb, m->remp, tol, &out->humerus);
    if (!st)
        st = kin_frames_forearm(out->ejc, out->wjc, &out->humerus, tol, &out->forearm);
    if (!st)
        st = kin_frames_hand(out->wjc, m->rfin, m->rwra, m->rwrb, tol, &out->hand);
    return st;
}

/* Frame i's segments from the poses; the GHJC is the upper-arm pose's origin. */
static int pose_segments(const kin_trial_job *j, size_t i, const kin_frames_tol *tol, kin_frames_segments *seg, double ghjc[3])
{
    kin_frames_frame f[KIN_NSEG];
    for (int s = 0; s < KIN_NSEG; s++) {
        int rc = kin_segpose_from_points(&j->pose[s][12 * i], j->left, &f[s]);
        if (rc)
            return rc;
    }
    int rc = kin_segpose_segments(&f[0], &f[1], &f[2], &f[3], tol->min_len, seg);
    if (!rc)
        memcpy(ghjc, seg->humerus.o, 3 * sizeof(double));
    return rc;
}

/* OBP's foot events (FP10, FP100, PKH) and the trial_lower_body measures of a trial whose
 * four events were found (kin/events.h, kin/lower.h; 008_lower_body.sql). */
static void lower_body(kin_trial_job *j)
{
    const kin_trial_params *p = j->p;
    size_t fc = j->ev.ev[KIN_EVENTS_FC].frame, br = j->ev.ev[KIN_EVENTS_BR].frame, mir = j->ev.ev[KIN_EVENTS_MIR].frame;
    kin_events_foot_input fi = {.n_frames = j->n, .rate_hz = j->rate, .plate_fz = j->fz, .n_analog = j->fz ? j->n_analog : 0,
                         .analog_per_frame = j->analog_per_frame, .body_weight_n = j->mass_kg * p->gravity,
                         .lead_knee = j->mk[KIN_TRIAL_TM_LKNE], .lead_ankle = j->mk[KIN_TRIAL_TM_LANK], .pkh_last_frame = fc};
    if (kin_events_foot_events_find(&fi, &j->foot))
        memset(&j->foot, 0, sizeof j->foot);
    for (int e = 0; e < KIN_EVENTS_FOOT_N; e++)
        j->foot_pct[e] = 100.0 * ((double)j->foot.ev[e].frame - (double)fc) / (double)(mir - fc);
    int pelvis = j->mk[KIN_TRIAL_TM_LASI] && j->mk[KIN_TRIAL_TM_RASI] && j->mk[KIN_TRIAL_TM_LPSI] && j->mk[KIN_TRIAL_TM_RPSI];
    int ankles = j->mk[KIN_TRIAL_TM_LANK] && j->mk[KIN_TRIAL_TM_RANK];
    if (!j->grf[0] && !pelvis && !ankles)
        return;
    j->has_lower = 1;
    j->lb.fp_is_fp100 = j->foot.ev[KIN_EVENTS_FOOT_FP100].found;
    size_t fp = j->lb.fp_frame = j->lb.fp_is_fp100 ? j->foot.ev[KIN_EVENTS_FOOT_FP100].frame : fc;
    j->lb.stride = j->lb.stride_angle = NAN;
    double r[3], l[3];
    get3(j->mk[KIN_TRIAL_TM_RANK], fp, r);
    get3(j->mk[KIN_TRIAL_TM_LANK], fp, l);
    if (ankles && kin_lower_stride(r, l, j->throw_dir, &j->lb.stride, &j->lb.stride_angle))
        j->lb.stride = j->lb.stride_angle = NAN;
    j->lb.pelvis[0] = j->lb.pelvis[1] = j->lb.pelvis[2] = j->lb.sep_fp = j->lb.sep_max = NAN;
    j->lb.pelvis_vel_max = j->lb.pelvis_to_torso_s = NAN;
    /* Pelvis rotation from the first frame to the last one any window needs (MIR for the
     * velocity peaks, FP and BR for the separation). */
    size_t a = 0, b = fp > mir ? fp : mir;
    double *rot = pelvis ? malloc(2 * (b - a + 1) * sizeof *rot) : NULL;
    for (size_t i = a; rot && i <= b; i++) {
        double la[3], ra[3], lp[3], rp[3], ang[3];
        kin_frames_frame pf;
        get3(j->mk[KIN_TRIAL_TM_LASI], i, la);
        get3(j->mk[KIN_TRIAL_TM_RASI], i, ra);
        get3(j->mk[KIN_TRIAL_TM_LPSI], i, lp);
        get3(j->mk[KIN_TRIAL_TM_RPSI], i, rp);
        rot[i - a] = NAN;
        if (!kin_lower_pelvis(la, ra, lp, rp, NULL, &pf) &&
            !kin_cardan_trunk(pf.R, j->throw_dir, KIN_CARDAN_LOCK_COS_DEFAULT, ang)) {
            rot[i - a] = ang[2];
            if (i == fp)
                memcpy(j->lb.pelvis, ang, sizeof ang);
        }
    }
    if (rot && !kin_cardan_unwrap(rot, b - a + 1)) {
        double *vel = rot + (b - a + 1);
        size_t pk = 0, tk = 0;
        double tmax = NAN;
        if (!kin_deriv_central(rot, b - a + 1, 1.0 / j->rate, KIN_DERIV_END_ONE_SIDED, vel, NULL))
            for (size_t i = a; i <= mir; i++) {
                if (isfinite(vel[i - a]) && !(vel[i - a] <= j->lb.pelvis_vel_max)) {
                    j->lb.pelvis_vel_max = vel[i - a];
                    pk = i;
                }
                double tv = j->qd[i * KIN_NQ + 5];
                if (isfinite(tv) && !(tv <= tmax)) {
                    tmax = tv;
                    tk = i;
                }
            }
        if (isfinite(j->lb.pelvis_vel_max) && isfinite(tmax))
            j->lb.pelvis_to_torso_s = ((double)tk - (double)pk) / j->rate;
        for (size_t i = a; i <= b; i++) {
            /* Both rotations are unwrapped on their own; the separation is taken modulo a turn. */
            double sep = remainder(rot[i - a] - j->q[i * KIN_NQ + 5], 2.0 * M_PI);
            if (i == fp)
                j->lb.sep_fp = sep;
            if (i >= fc && i <= br && isfinite(sep) && !(sep <= j->lb.sep_max))
                j->lb.sep_max = sep;
        }
    }
    free(rot);
    for (int k = 0; k < 2; k++)
        j->lb.has_peak[k] = j->grf[k] && !kin_lower_grf_peaks(j->grf[k], j->n_grf, j->analog_rate, j->throw_dir, k == 0,
                                                              &j->lb.peak[k]);
    double *const *m = j->mk;
    const kin_com_trial ct = {
        .n = j->n, .rate_hz = j->rate, .lasi = m[KIN_TRIAL_TM_LASI], .rasi = m[KIN_TRIAL_TM_RASI], .lpsi = m[KIN_TRIAL_TM_LPSI],
        .rpsi = m[KIN_TRIAL_TM_RPSI], .lthi = m[KIN_TRIAL_TM_LTHI], .lkne = m[KIN_TRIAL_TM_LKNE], .ltib = m[KIN_TRIAL_TM_LTIB],
        .lank = m[KIN_TRIAL_TM_LANK], .lhee = m[KIN_TRIAL_TM_LHEE], .ltoe = m[KIN_TRIAL_TM_LTOE], .rthi = m[KIN_TRIAL_TM_RTHI],
        .rkne = m[KIN_TRIAL_TM_RKNE], .rtib = m[KIN_TRIAL_TM_RTIB], .rank = m[KIN_TRIAL_TM_RANK], .rhee = m[KIN_TRIAL_TM_RHEE],
        .rtoe = m[KIN_TRIAL_TM_RTOE], .lfhd = m[KIN_TRIAL_TM_LFHD], .rfhd = m[KIN_TRIAL_TM_RFHD], .lbhd = m[KIN_TRIAL_TM_LBHD],
        .rbhd = m[KIN_TRIAL_TM_RBHD], .c7 = m[KIN_TRIAL_TM_C7], .t10 = m[KIN_TRIAL_TM_T10], .clav = m[KIN_TRIAL_TM_CLAV],
        .ghjc = j->ghjc_path, .relb = m[KIN_TRIAL_TM_RELB], .remp = m[KIN_TRIAL_TM_REMP], .rwra = m[KIN_TRIAL_TM_RWRA],
        .rwrb = m[KIN_TRIAL_TM_RWRB], .rfin = m[KIN_TRIAL_TM_RFIN], .lsho = m[KIN_TRIAL_TM_LSHO], .lelb = m[KIN_TRIAL_TM_LELB],
        .lwra = m[KIN_TRIAL_TM_LWRA], .lwrb = m[KIN_TRIAL_TM_LWRB], .lfin = m[KIN_TRIAL_TM_LFIN], .trunk_rotation = j->q + 5,
        .rot_stride = KIN_NQ, .throw_dir = j->throw_dir, .fp = fp, .br = br, .mir = mir,
        .pkh = j->foot.ev[KIN_EVENTS_FOOT_PKH].found ? j->foot.ev[KIN_EVENTS_FOOT_PKH].frame : (size_t)-1};
    if (kin_com_run(&ct, &p->com, &j->lb.com))
        kin_com_result_nan(&j->lb.com);
}

/* The per-trial computation of trial.h on the work copy.  Sets j->failed and j->reason when the
 * trial cannot be computed. */
static void compute_job(kin_trial_job *j, kin_trial_ws *ws)
{
    const kin_trial_params *p = j->p;
    size_t n = j->n;
    char why[400];
    if (prepare_markers(j, ws, why, sizeof why) || (j->pose[0] && prepare_poses(j, ws, why, sizeof why))) {
        job_fail(j, "%s", why);
        return;
    }
    double *R = malloc(n * KIN_NSEG * 9 * sizeof *R);
    double *ghjc = j->ghjc_path = malloc(n * 3 * sizeof *ghjc);
    kin_frames_frame *trunks = malloc(n * sizeof *trunks);
    double *hand_end = malloc(n * 3 * sizeof *hand_end);
    double *wjc = malloc(n * 3 * sizeof *wjc);
    double *tmp = malloc(n * sizeof *tmp);
    double *tmp2 = malloc(n * sizeof *tmp2);
    double *tmp3 = malloc(n * sizeof *tmp3);
    double *om = malloc(n * 3 * sizeof *om);
    kin_frames_markers *mk = malloc(n * sizeof *mk);
    kin_frames_segments *seg = malloc(n * sizeof *seg);
    j->q = malloc(n * KIN_NQ * sizeof *j->q);
    j->qd = malloc(n * KIN_NQ * sizeof *j->qd);
    j->qdd = malloc(n * KIN_NQ * sizeof *j->qdd);
    j->omega = malloc(n * KIN_NSEG * 3 * sizeof *j->omega);
    j->valid = malloc(n);
    if (!R || !ghjc || !trunks || !hand_end || !wjc || !tmp || !tmp2 || !tmp3 || !om || !mk || !seg || !j->q || !j->qd ||
        !j->qdd || !j->omega || !j->valid) {
        job_fail(j, "out of memory for %zu frames", n);
        goto out;
    }
    const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
    size_t n_valid = 0, first_frame = 0;
    const char *first_step = NULL, *first_msg = NULL;
    for (size_t i = 0; i < n; i++) {
        if (j->pose[0])
            memset(&mk[i], 0, sizeof mk[i]);
        else
            fill_markers(j, i, &mk[i]);
        double *q = &j->q[i * KIN_NQ];
        double ejc[3], w[3];
        kin_frames_frame trunk;
        double ang[3], flex;
        const char *step = NULL, *msg = NULL;
        int src;
        if (j->pose[0] && (src = pose_segments(j, i, &tol, &seg[i], &ghjc[3 * i])))
            step = "segment poses", msg = kin_segpose_strerror(src);
        else if (!j->pose[0] && (src = kin_frames_joint_centres(&mk[i], &tol, ejc, w)))
            step = "joint centres", msg = kin_frames_strerror(src);
        else if (!j->pose[0] && (src = kin_frames_trunk(&mk[i], &tol, &trunk)))
            step = "trunk frame", msg = kin_frames_strerror(src);
        else if (!j->pose[0] && place_ghjc(j, &mk[i], ejc, &trunk, &ghjc[3 * i]))
            step = "GHJC", msg = "degenerate shoulder markers";
        else if (!j->pose[0] && (src = build_segments(&mk[i], &trunk, ejc, w, &ghjc[3 * i], &tol, &seg[i])))
            step = "segment frames", msg = kin_frames_strerror(src);
        else if ((src = kin_cardan_trunk(seg[i].trunk.R, j->throw_dir, KIN_CARDAN_LOCK_COS_DEFAULT, &q[3])))
            step = "trunk angles", msg = kin_cardan_strerror(src);
        else if ((src = kin_cardan_gh(seg[i].trunk.R, seg[i].humerus.R, KIN_CARDAN_LOCK_COS_DEFAULT, &q[6])))
            step = "GH angles", msg = kin_cardan_strerror(src);
        else if ((src = kin_cardan_elbow(seg[i].humerus.R, seg[i].forearm.R, &flex, NULL)))
            step = "elbow angle", msg = kin_cardan_strerror(src);
        else if ((src = kin_cardan_wrist(seg[i].forearm.R, seg[i].hand.R, KIN_CARDAN_LOCK_COS_DEFAULT, ang)))
            step = "wrist angles", msg = kin_cardan_strerror(src);
        int ok = step == NULL;
        if (!ok && !first_step) {
            first_step = step;
            first_msg = msg;
            first_frame = i;
        }
        j->valid[i] = (unsigned char)ok;
        if (!ok) {
            for (int c = 0; c < KIN_NQ; c++)
                q[c] = NAN;
            for (int k = 0; k < 3; k++)
                ghjc[3 * i + k] = wjc[3 * i + k] = NAN;
            for (size_t k = 0; k < KIN_NSEG * 9; k++)
                R[i * KIN_NSEG * 9 + k] = NAN;
            j->frames_invalid++;
            continue;
        }
        n_valid++;
        trunks[i] = seg[i].trunk;
        memcpy(q, seg[i].trunk.o, sizeof seg[i].trunk.o);
        q[9] = flex;
        memcpy(&q[10], ang, sizeof ang);
        memcpy(&wjc[3 * i], seg[i].wjc, sizeof seg[i].wjc);
        memcpy(&R[(i * KIN_NSEG + 0) * 9], seg[i].trunk.R, 9 * sizeof(double));
        memcpy(&R[(i * KIN_NSEG + 1) * 9], seg[i].humerus.R, 9 * sizeof(double));
        memcpy(&R[(i * KIN_NSEG + 2) * 9], seg[i].forearm.R, 9 * sizeof(double));
        memcpy(&R[(i * KIN_NSEG + 3) * 9], seg[i].hand.R, 9 * sizeof(double));
    }
    if (n_valid == 0) {
        j->failed = 1;
        snprintf(j->reason, sizeof j->reason, "no frame with usable markers in %zu frames (frame %zu: %s: %s)", n,
                 first_frame, first_step ? first_step : "-", first_msg ? first_msg : "-");
        goto out;
    }
    int rc = j->pose[0] ? kin_segpose_lengths(seg, j->valid, j->pelvis, n, &p->pose_dims, j->L)
                        : kin_frames_lengths(mk, seg, ghjc, j->valid, n, j->L, NULL);
    if (rc) {
        job_fail(j, "segment lengths: %s", j->pose[0] ? kin_segpose_strerror(rc) : kin_frames_strerror(rc));
        goto out;
    }
    /* Invalid frames carry NaN in ghjc, which the trunk mean skips. */
    for (size_t i = 0; i < n; i++)
        if (!j->valid[i])
            memset(&trunks[i], 0, sizeof trunks[i]);
    if ((rc = kin_ghjc_trunk_mean(trunks, ghjc, n, j->ghjc_trunk, NULL))) {
        job_fail(j, "GHJC in the trunk frame: %s", kin_ghjc_strerror(rc));
        goto out;
    }
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            hand_end[3 * i + k] = j->valid[i] ? wjc[3 * i + k] - j->L[6] * R[(i * KIN_NSEG + 3) * 9 + 3 * k + 2] : NAN;
    /* Unwrap the angles, then differentiate every coordinate. */
    double h = 1.0 / j->rate;
    double lambda = 0;
    if (p->spline) {
        if (kin_deriv_spline_lambda(p->spline_cutoff_hz, j->rate, &lambda)) {
            job_fail(j, "deriv_spline_cutoff_hz %g is invalid at %g Hz", p->spline_cutoff_hz, j->rate);
            goto out;
        }
        if (ws->deriv_n < n) {
            kin_deriv_ws_free(ws->deriv);
            ws->deriv = NULL;
            ws->deriv_n = 0;
            if (kin_deriv_ws_alloc(&ws->deriv, n)) {
                job_fail(j, "out of memory for the smoothing spline");
                goto out;
            }
            ws->deriv_n = n;
        }
    }
    for (size_t c = 0; c < KIN_NQ; c++) {
        double *x = column(j->q, KIN_NQ, c, n, tmp);
        if (c >= 3 && kin_cardan_unwrap(x, n)) {
            job_fail(j, "angle unwrapping failed");
            goto out;
        }
        rc = p->spline ? kin_deriv_smoothing_spline(ws->deriv, x, n, h, lambda, NULL, tmp2, tmp3)
                       : kin_deriv_central(x, n, h, KIN_DERIV_END_ONE_SIDED, tmp2, tmp3);
        if (rc) {
            job_fail(j, "derivatives: %s", kin_deriv_strerror(rc));
            goto out;
        }
        for (size_t i = 0; i < n; i++) {
            j->q[i * KIN_NQ + c] = x[i];
            j->qd[i * KIN_NQ + c] = tmp2[i];
            j->qdd[i * KIN_NQ + c] = tmp3[i];
        }
    }
    /* Segment angular velocities, each from its own rotation series. */
    double *Rs = malloc(n * 9 * sizeof *Rs);
    if (!Rs) {
        job_fail(j, "out of memory for the rotation series");
        goto out;
    }
    for (size_t s = 0; s < KIN_NSEG; s++) {
        for (size_t i = 0; i < n; i++)
            memcpy(&Rs[9 * i], &R[(i * KIN_NSEG + s) * 9], 9 * sizeof(double));
        if (n >= 3 && kin_cardan_omega(Rs, n, h, om, NULL, NULL) == 0) {
            for (size_t i = 0; i < n; i++)
                memcpy(&j->omega[(i * KIN_NSEG + s) * 3], &om[3 * i], 3 * sizeof(double));
        } else {
            for (size_t i = 0; i < n; i++)
                for (int k = 0; k < 3; k++)
                    j->omega[(i * KIN_NSEG + s) * 3 + (size_t)k] = NAN;
        }
    }
    free(Rs);
    if (j->is_pitch)
        events_and_cycle(j, hand_end, wjc, tmp);
    if (j->is_pitch && j->events_ok)
        lower_body(j);
out:
    free(R);
    free(trunks);
    free(hand_end);
    free(wjc);
    free(tmp);
    free(tmp2);
    free(tmp3);
    free(om);
    free(mk);
    free(seg);
}
/* ---- the trial-mean landmarks (trial.h) ----------------------------------------------------- */

static void to_trunk(const kin_frames_frame *T, const double p[3], double out[3])
{
    for (int c = 0; c < 3; c++)
        out[c] = T->R[c] * (p[0] - T->o[0]) + T->R[3 + c] * (p[1] - T->o[1]) + T->R[6 + c] * (p[2] - T->o[2]);
}

/* RSAC, CLAV and RSAA in the trunk frame, averaged over the frames with valid kinematics
 * whose unfiltered trunk, shoulder and elbow markers are all present; RSAA at the pose_rsaa_
 * offset from the trial-mean GHJC when the trial has no RSAA; all three at their pose_
 * offsets for a markerless trial.  Needs j->valid, j->q and j->ghjc_trunk. */
static void landmarks(kin_trial_job *j)
{
    const kin_trial_params *p = j->p;
    if (j->pose[0]) {
        for (int c = 0; c < 3; c++) {
            j->rsac[c] = j->ghjc_trunk[c] + p->pose_lm[0][c];
            j->clav[c] = j->ghjc_trunk[c] + p->pose_lm[1][c];
            j->rsaa[c] = j->ghjc_trunk[c] + p->pose_lm[2][c];
        }
        j->has_landmarks = 1;
        snprintf(j->landmark_note, sizeof j->landmark_note,
                 "segment poses: RSAC, CLAV and RSAA at the pose_ offsets from the trial-mean GHJC");
        return;
    }
    static const int need[] = {KIN_TRIAL_TM_C7,   KIN_TRIAL_TM_T10,  KIN_TRIAL_TM_CLAV, KIN_TRIAL_TM_STRN,
                               KIN_TRIAL_TM_RSAA, KIN_TRIAL_TM_RSAC, KIN_TRIAL_TM_RELB, KIN_TRIAL_TM_REMP};
    const int with_rsaa = j->raw[KIN_TRIAL_TM_RSAA] != NULL;
    size_t used = 0;
    double sum[3][3] = {{0}};
    for (size_t i = 0; i < j->n; i++) {
        const double *q = &j->q[i * KIN_NQ];
        if (!j->valid[i] || !isfinite(q[6]) || !isfinite(q[7]))
            continue;
        int ok = 1;
        for (size_t k = 0; ok && k < sizeof need / sizeof need[0]; k++) {
            const double *x = j->raw[need[k]];
            if (need[k] == KIN_TRIAL_TM_RSAA && !with_rsaa)
                continue;
            ok = x && isfinite(x[3 * i]) && isfinite(x[3 * i + 1]) && isfinite(x[3 * i + 2]);
        }
        if (!ok)
            continue;
        kin_frames_markers km;
        memset(&km, 0, sizeof km);
        memcpy(km.c7, &j->raw[KIN_TRIAL_TM_C7][3 * i], sizeof km.c7);
        memcpy(km.t10, &j->raw[KIN_TRIAL_TM_T10][3 * i], sizeof km.t10);
        memcpy(km.clav, &j->raw[KIN_TRIAL_TM_CLAV][3 * i], sizeof km.clav);
        memcpy(km.strn, &j->raw[KIN_TRIAL_TM_STRN][3 * i], sizeof km.strn);
        kin_frames_frame T;
        const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
        if (kin_frames_trunk(&km, &tol, &T))
            continue;
        double v[3];
        to_trunk(&T, &j->raw[KIN_TRIAL_TM_RSAC][3 * i], v);
        for (size_t c = 0; c < 3; c++)
            sum[0][c] += v[c];
        to_trunk(&T, &j->raw[KIN_TRIAL_TM_CLAV][3 * i], v);
        for (size_t c = 0; c < 3; c++)
            sum[1][c] += v[c];
        if (with_rsaa) {
            to_trunk(&T, &j->raw[KIN_TRIAL_TM_RSAA][3 * i], v);
            for (size_t c = 0; c < 3; c++)
                sum[2][c] += v[c];
        }
        used++;
    }
    if (!used) {
        snprintf(j->landmark_note, sizeof j->landmark_note,
                 "no frame with valid kinematics and the trunk, shoulder and elbow markers: the trial-mean GHJC "
                 "and muscle origins cannot be placed");
        return;
    }
    for (size_t c = 0; c < 3; c++) {
        j->rsac[c] = sum[0][c] / (double)used;
        j->clav[c] = sum[1][c] / (double)used;
        j->rsaa[c] = with_rsaa ? sum[2][c] / (double)used : j->ghjc_trunk[c] + p->pose_lm[2][c];
    }
    j->has_landmarks = 1;
    snprintf(j->landmark_note, sizeof j->landmark_note, "%s",
             with_rsaa ? "markers" : "markers; no RSAA: RSAA at the pose_rsaa_ offset from the trial-mean GHJC");
}

/* ---- the entry points --------------------------------------------------------------------- */

/* Copies the input into the work copy j (zeroed by the caller); with take, the markers are
 * take[] itself (kin_trial_compute_take), not copies.  Returns 0, or -1 (memory). */
static int job_init(kin_trial_job *j, const kin_trial_params *p, const kin_trial_input *in, double **take)
{
    static const int landmark_markers[] = {KIN_TRIAL_TM_C7,   KIN_TRIAL_TM_T10,  KIN_TRIAL_TM_CLAV, KIN_TRIAL_TM_STRN,
                                           KIN_TRIAL_TM_RSAA, KIN_TRIAL_TM_RSAC, KIN_TRIAL_TM_RELB, KIN_TRIAL_TM_REMP};
    size_t n = in->n;
    j->p = p;
    j->n = n;
    j->rate = in->rate;
    j->is_pitch = in->is_pitch;
    j->left = in->left;
    memcpy(j->throw_dir, in->throw_dir, sizeof j->throw_dir);
    j->ghjc = in->ghjc;
    j->has_fc_event = in->has_fc_event;
    j->has_release = in->has_release;
    j->fc_event_frame = in->fc_event_frame;
    j->release_frame = in->release_frame;
    j->fz = in->fz;
    j->n_analog = in->n_analog;
    j->analog_per_frame = in->analog_per_frame;
    j->mass_kg = in->mass_kg;
    j->height_m = in->height_m;
    j->n_grf = in->n_grf;
    j->analog_rate = in->analog_rate;
    for (int m = 0; m < KIN_TRIAL_TM_COUNT; m++)
        if (take) {
            j->mk[m] = take[m];
            take[m] = NULL;
        } else if (in->mk[m] && !(j->mk[m] = copy_of(in->mk[m], n * 3))) {
            return -1;
        }
    for (int s = 0; s < KIN_NSEG; s++)
        if (in->pose[s] && !(j->pose[s] = copy_of(in->pose[s], n * 12)))
            return -1;
    if (in->pelvis && !(j->pelvis = copy_of(in->pelvis, n * 3)))
        return -1;
    if (!j->pose[0]) {
        j->no_cluster = !j->mk[KIN_TRIAL_TM_RSAA] || !j->mk[KIN_TRIAL_TM_RSPC];
        for (size_t k = 0; k < sizeof landmark_markers / sizeof landmark_markers[0]; k++) {
            int m = landmark_markers[k];
            if (j->mk[m] && !(j->raw[m] = copy_of(j->mk[m], n * 3)))
                return -1;
            if (j->left)
                kin_frames_mirror_points(j->raw[m], n);
        }
    }
    /* The ground reaction forces: mirrored for a left-hander, low-passed at grf_cutoff_hz; a
     * cutoff the analog rate cannot carry leaves no force (and no peaks). */
    for (int k = 0; k < 2; k++)
        if (in->grf[k] && !(j->grf[k] = copy_of(in->grf[k], in->n_grf * 3)))
            return -1;
    for (int k = 0; k < 2; k++)
        for (size_t s = 0; j->left && j->grf[k] && s < j->n_grf; s++)
            j->grf[k][3 * s + 1] = -j->grf[k][3 * s + 1];
    kin_filter *f = NULL;
    if (j->grf[0] && kin_filter_alloc(&f, (size_t)p->filter_order / 2, p->grf_cutoff_hz, in->analog_rate,
                                    KIN_FILTER_CUTOFF_ZERO_LAG) == 0) {
        /* Both plates in one call (side by side when both are whole; filter.h); memory
         * running out there leaves the trial without forces. */
        double *g[2];
        unsigned char *gv[2] = {NULL, NULL};
        size_t ng = 0;
        for (int k = 0; k < 2; k++)
            if (j->grf[k])
                g[ng++] = j->grf[k];
        if (kin_filter_run_xyz_many(f, g, gv, ng, j->n_grf, NULL))
            for (int k = 0; k < 2; k++) {
                free(j->grf[k]);
                j->grf[k] = NULL;
            }
    } else {
        for (int k = 0; k < 2; k++) {
            free(j->grf[k]);
            j->grf[k] = NULL;
        }
    }
    kin_filter_free(f);
    return 0;
}

/* Hands the results of j over to r. */
static void job_results(kin_trial_job *j, kin_trial_result *r)
{
    r->failed = j->failed;
    memcpy(r->reason, j->reason, sizeof r->reason);
    r->ghjc_functional = !j->pose[0] && j->ghjc && j->ghjc->functional && !j->no_cluster;
    r->no_cluster = j->no_cluster;
    r->gaps = j->gaps;
    r->frames_invalid = j->frames_invalid;
    memcpy(r->L, j->L, sizeof r->L);
    r->q = j->q;
    r->qd = j->qd;
    r->qdd = j->qdd;
    r->omega = j->omega;
    r->ghjc_path = j->ghjc_path;
    r->valid = j->valid;
    r->cycle = j->cycle;
    j->q = j->qd = j->qdd = j->omega = j->ghjc_path = j->cycle = NULL;
    j->valid = NULL;
    memcpy(r->ghjc_trunk, j->ghjc_trunk, sizeof r->ghjc_trunk);
    r->has_landmarks = j->has_landmarks;
    memcpy(r->rsac, j->rsac, sizeof r->rsac);
    memcpy(r->clav, j->clav, sizeof r->clav);
    memcpy(r->rsaa, j->rsaa, sizeof r->rsaa);
    memcpy(r->landmark_note, j->landmark_note, sizeof r->landmark_note);
    r->events_ok = j->events_ok;
    memcpy(r->events_reason, j->events_reason, sizeof r->events_reason);
    r->ev = j->ev;
    memcpy(r->pct, j->pct, sizeof r->pct);
    r->peak_ir = j->peak_ir;
    r->peak_elbow_ext = j->peak_elbow_ext;
    r->foot = j->foot;
    memcpy(r->foot_pct, j->foot_pct, sizeof r->foot_pct);
    r->has_lower = j->has_lower;
    r->lb = j->lb;
}

/* kin_trial_compute, or with take kin_trial_compute_take. */
static int trial_compute(const kin_trial_params *p, const kin_trial_input *in, double **take, kin_trial_ws *ws,
                         kin_trial_result *r)
{
    memset(r, 0, sizeof *r);
    kin_trial_job *j = calloc(1, sizeof *j);
    if (!j) {
        for (int m = 0; take && m < KIN_TRIAL_TM_COUNT; m++) {
            free(take[m]);
            take[m] = NULL;
        }
        r->failed = 1;
        snprintf(r->reason, sizeof r->reason, "out of memory");
        return -1;
    }
    if (!p || !in || !ws || in->n < 3 || !(in->rate > 0)) {
        for (int m = 0; take && m < KIN_TRIAL_TM_COUNT; m++) {
            free(take[m]);
            take[m] = NULL;
        }
        job_fail(j, "kin_trial_compute: no parameters, workspace, frames (>= 3) or point rate");
    } else if (job_init(j, p, in, take))
        job_fail(j, "out of memory for %zu frames", in->n);
    else
        compute_job(j, ws);
    if (!j->failed)
        landmarks(j);
    job_results(j, r);
    job_free(j);
    free(j);
    return r->failed ? -1 : 0;
}

int kin_trial_compute(const kin_trial_params *p, const kin_trial_input *in, kin_trial_ws *ws, kin_trial_result *r)
{
    return trial_compute(p, in, NULL, ws, r);
}

int kin_trial_compute_take(const kin_trial_params *p, const kin_trial_input *in, double *mk[KIN_TRIAL_TM_COUNT],
                           kin_trial_ws *ws, kin_trial_result *r)
{
    return trial_compute(p, in, mk, ws, r);
}

void kin_trial_result_free(kin_trial_result *r)
{
    if (!r)
        return;
    free(r->q);
    free(r->qd);
    free(r->qdd);
    free(r->omega);
    free(r->ghjc_path);
    free(r->valid);
    free(r->cycle);
    r->q = r->qd = r->qdd = r->omega = r->ghjc_path = r->cycle = NULL;
    r->valid = NULL;
}

int kin_trial_ghjc_fit(const kin_trial_params *p, const kin_trial_input *in, kin_trial_ws *ws, kin_ghjc_fit *fit,
                       char *why, size_t nwhy)
{
    kin_trial_job *j = calloc(1, sizeof *j);
    int rc = -1;
    if (!j || job_init(j, p, in, NULL)) {
        snprintf(why, nwhy, "out of memory");
    } else if (j->no_cluster || j->pose[0]) {
        snprintf(why, nwhy, "no shoulder cluster (RSAA, RSPC) for the functional fit");
    } else if (!prepare_markers(j, ws, why, nwhy)) {
        double *ejc = malloc(j->n * 3 * sizeof *ejc);
        if (!ejc) {
            snprintf(why, nwhy, "out of memory");
        } else {
            const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
            for (size_t i = 0; i < j->n; i++) {
                kin_frames_markers m;
                double w[3];
                fill_markers(j, i, &m);
                if (kin_frames_joint_centres(&m, &tol, &ejc[3 * i], w))
                    ejc[3 * i] = ejc[3 * i + 1] = ejc[3 * i + 2] = NAN;
            }
            int frc = kin_ghjc_functional(j->mk[KIN_TRIAL_TM_RSAA], j->mk[KIN_TRIAL_TM_RSAC], j->mk[KIN_TRIAL_TM_RSPC], ejc, j->n,
                                          &p->ghjc_opts, fit);
            free(ejc);
            if (frc == 0)
                rc = 0;
            else
                snprintf(why, nwhy, "%s", kin_ghjc_strerror(frc));
        }
    }
    if (j)
        job_free(j);
    free(j);
    return rc;
}
