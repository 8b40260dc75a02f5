/* compute_kin.c - the kinematics stage (compute_kin.h; MODEL.md 1-3, 6, 7).
 *
 * The calling thread reads each trial's rows into a kin_job (markers decoded to doubles,
 * C3D events, the lead-foot plate's vertical force), hands it to the worker threads, and
 * stores the finished jobs in trial order, one transaction each.  Workers run the pure part
 * (compute_job) with workspaces of their own; only the calling thread touches SQLite.  The
 * functional GHJC of a session is fitted by the calling thread when it meets the session's
 * first trial, before any of the session's trials is handed out, so every worker sees the
 * finished fit.  Pitching trials also get Driveline OpenBiomechanics' foot-plant events and
 * lower-body measures (kin/events.h, kin/lower.h; 008_lower_body.sql): the reader turns every
 * force plate into a lab ground reaction force, the worker finds the events and peaks. */
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "base/hash.h"
#include "kin/cardan.h"
#include "kin/cycle.h"
#include "kin/deriv.h"
#include "kin/events.h"
#include "kin/filter.h"
#include "kin/frames.h"
#include "kin/gapfill.h"
#include "kin/ghjc.h"
#include "kin/segpose.h"
#include "kin/com.h"
#include "kin/lower.h"
#include "names.h"
#include "base/progress.h"
#include "base/sbuf.h"
#include "base/version.h"

#define KIN_NQ 13       /* skeletal coordinates (MODEL.md 3) */
#define KIN_NANG 10     /* angles among them: coordinates 3..12 */
#define KIN_NSEG 4      /* trunk, humerus, forearm, hand */
#define KIN_MAX_JOBS 64
#define KIN_WINDOW_PER_JOB 4
#define KIN_MAX_FRAMES 1000000u  /* over an hour at 250 Hz: a longer trial is refused, not allocated (~2 KiB a frame) */
#define KIN_MAX_DELETES 8          /* statements in kin_delete.sql, at most */
#define KIN_CHECKPOINT_PAGES 16384 /* WAL pages between checkpoints (64 MiB at 4 KiB pages) */
#define KIN_MAX_CAL 256          /* entries of a stored calibration matrix (16 x 16, the C3D reader's cap) */

static const char *const angle_names[KIN_NANG] = {
    "trunk_tilt",   "trunk_lean",    "trunk_rotation",        "gh_abduction",   "gh_horizontal_abduction",
    "gh_rotation",  "elbow_flexion", "wrist_flexion",         "wrist_ulnar_deviation", "wrist_pronation"};

/* The model markers the stage reads, by index.  The first KIN_NREQ are required. */
enum {
    M_C7, M_T10, M_CLAV, M_STRN, M_RSAA, M_RSAC, M_RSPC, M_RELB, M_REMP, M_RWRA, M_RWRB, M_RFIN,
    M_LHEE, M_LTOE, M_BALL1, M_BALL2,
    M_LKNE, M_LANK, M_RANK, M_LASI, M_RASI, M_LPSI, M_RPSI, /* lower body: OBP's events and trial_lower_body */
    M_LTHI, M_LTIB, M_RTHI, M_RKNE, M_RTIB, M_RHEE, M_RTOE, M_LFHD, M_RFHD, M_LBHD, M_RBHD, /* kin/com.h */
    M_LSHO, M_LELB, M_LWRA, M_LWRB, M_LFIN,
    M_COUNT
};
#define KIN_NREQ 12
/* The landmarks and frames of MODEL.md 2 and the markers each needs, for the message of a
 * trial that lacks some.  RSAA and RSPC, the rest of the shoulder cluster, are not required:
 * without them the GHJC is the offset of MODEL.md 2 and the trial says so (ghjc_note). */
static const struct {
    const char *what;
    int marker[4];  /* M_ indices, -1 past the last */
} marker_needs[] = {
    {"trunk frame T", {M_C7, M_T10, M_CLAV, M_STRN}},
    {"GHJC offset from the acromion", {M_RSAC, -1, -1, -1}},
    {"elbow centre EJC and humerus frame H", {M_RELB, M_REMP, -1, -1}},
    {"wrist centre WJC and forearm frame F", {M_RWRA, M_RWRB, -1, -1}},
    {"hand frame W", {M_RWRA, M_RWRB, M_RFIN, -1}},
};
static const char *const marker_names[M_COUNT] = {"C7",   "T10",  "CLAV", "STRN", "RSAA", "RSAC",
                                                  "RSPC", "RELB", "REMP", "RWRA", "RWRB", "RFIN",
                                                  "LHEE", "LTOE", "BALL1", "BALL2",
                                                  "LKNE", "LANK", "RANK", "LASI", "RASI", "LPSI", "RPSI",
                                                  "LTHI", "LTIB", "RTHI", "RKNE", "RTIB", "RHEE", "RTOE", "LFHD",
                                                  "RFHD", "LBHD", "RBHD", "LSHO", "LELB", "LWRA", "LWRB", "LFIN"};

/* ---- parameters ------------------------------------------------------------------------ */

typedef struct kin_params {
    size_t max_gap;
    double cutoff_hz;
    int filter_order;          /* of the whole zero-lag filter (model_param filter_order) */
    int spline;                /* deriv_method = spline */
    char deriv_method[16];
    double spline_cutoff_hz;
    double ghjc_offset_factor;
    kin_ghjc_opts ghjc_opts;
    kin_event_params ev;
    size_t cycle_points;
    int landmark;              /* cycle_registration = landmark */
    char registration[16];
    double landmark_mer_pct, landmark_br_pct;
    double jump_max_m;
    double gravity, grf_cutoff_hz;
    char param_hash[33];
    const char *version;
    kin_segpose_map pose_map;  /* pose_labels, pose_axes: which pose is which segment */
    kin_segpose_dims pose_dims; /* pose_*: what poses do not give */
    kin_com_params com;        /* the lead knee and the centre of mass (kin/com.h) */
} kin_params;

static int param_num(sqlite3 *db, const char *name, double *v, pl_err *err)
{
    int rc = db_param_double(db, name, v, err);
    if (rc)
        return pl_fail(err, PL_EDATA, "model parameter %s is missing or not a number", name);
    if (!isfinite(*v))
        return pl_fail(err, PL_EDATA, "model parameter %s is not finite", name);
    return PL_OK;
}

static int load_params(sqlite3 *db, kin_params *p, pl_err *err)
{
    double v[16];
    static const char *const names[] = {"max_gap",          "filter_cutoff_hz",     "filter_order",
                                        "deriv_spline_cutoff_hz", "ghjc_offset_factor", "fc_force_threshold_n",
                                        "fc_foot_speed_mps", "mer_window_s",        "br_median_frames",
                                        "br_distance_m",    "br_wrist_lag_s",       "mir_window_s",
                                        "event_max_iterations", "cycle_points",     "marker_jump_max_m",
                                        "ghjc_min_rcond"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        int rc = param_num(db, names[i], &v[i], err);
        if (rc)
            return rc;
    }
    double lm_mer, lm_br, min_frames;
    int rc = param_num(db, "cycle_landmark_mer_pct", &lm_mer, err);
    if (!rc)
        rc = param_num(db, "cycle_landmark_br_pct", &lm_br, err);
    if (!rc)
        rc = param_num(db, "ghjc_min_frames", &min_frames, err);
    if (rc)
        return rc;
    if (v[0] < 0 || v[0] != floor(v[0]))
        return pl_fail(err, PL_EDATA, "max_gap must be a whole number of frames >= 0, not %g", v[0]);
    p->max_gap = (size_t)v[0];
    p->cutoff_hz = v[1];
    if (v[2] < 2 || v[2] > 2 * KIN_FILT_MAX_ORDER || fmod(v[2], 2.0) != 0)
        return pl_fail(err, PL_EDATA, "filter_order must be even (a zero-lag filter runs each pass at half the order), "
                                      "2..%d, not %g", 2 * KIN_FILT_MAX_ORDER, v[2]);
    p->filter_order = (int)v[2];
    p->spline_cutoff_hz = v[3];
    p->ghjc_offset_factor = v[4];
    p->ev.fc_force_threshold_n = v[5];
    p->ev.fc_foot_speed_threshold_mps = v[6];
    p->ev.mer_window_s = v[7];
    if (v[8] < 1 || v[8] > KIN_EVENT_MAX_BASELINE || v[8] != floor(v[8]))
        return pl_fail(err, PL_EDATA, "br_median_frames must be a whole number 1..%d, not %g", KIN_EVENT_MAX_BASELINE, v[8]);
    p->ev.br_baseline_frames = (size_t)v[8];
    p->ev.br_distance_threshold_m = v[9];
    p->ev.br_wrist_lag_s = v[10];
    p->ev.mir_window_s = v[11];
    if (v[12] < 1 || v[12] != floor(v[12]) || v[12] > 1000)
        return pl_fail(err, PL_EDATA, "event_max_iterations must be a whole number 1..1000, not %g", v[12]);
    p->ev.max_iterations = (size_t)v[12];
    if (v[13] < 2 || v[13] != floor(v[13]) || v[13] > 100001)
        return pl_fail(err, PL_EDATA, "cycle_points must be a whole number 2..100001, not %g", v[13]);
    p->cycle_points = (size_t)v[13];
    if (!(v[14] > 0))
        return pl_fail(err, PL_EDATA, "marker_jump_max_m must be positive, not %g", v[14]);
    p->jump_max_m = v[14];
    p->ghjc_opts = KIN_GHJC_OPTS_DEFAULT;
    p->ghjc_opts.min_rcond = v[15];
    if (min_frames < 1 || min_frames != floor(min_frames))
        return pl_fail(err, PL_EDATA, "ghjc_min_frames must be a whole number >= 1, not %g", min_frames);
    p->ghjc_opts.min_frames = (size_t)min_frames;
    for (size_t i = 0; i < kin_com_param_count(); i++)
        if ((rc = param_num(db, kin_com_param_name(i), kin_com_param_slot(&p->com, i), err)))
            return rc;
    if ((rc = param_num(db, "gravity", &p->gravity, err)) ||
        (rc = param_num(db, "grf_filter_cutoff_hz", &p->grf_cutoff_hz, err)))
        return rc;
    if (!(p->grf_cutoff_hz > 0))
        return pl_fail(err, PL_EDATA, "grf_filter_cutoff_hz must be positive, not %g", p->grf_cutoff_hz);
    p->landmark_mer_pct = lm_mer;
    p->landmark_br_pct = lm_br;
    if ((rc = db_param_text(db, "deriv_method", p->deriv_method, sizeof p->deriv_method, err)))
        return pl_fail(err, PL_EDATA, "model parameter deriv_method is missing or not text");
    if (strcmp(p->deriv_method, "central") && strcmp(p->deriv_method, "spline"))
        return pl_fail(err, PL_EDATA, "deriv_method must be central or spline, not \"%s\"", p->deriv_method);
    p->spline = !strcmp(p->deriv_method, "spline");
    if ((rc = db_param_text(db, "cycle_registration", p->registration, sizeof p->registration, err)))
        return pl_fail(err, PL_EDATA, "model parameter cycle_registration is missing or not text");
    if (strcmp(p->registration, "linear") && strcmp(p->registration, "landmark"))
        return pl_fail(err, PL_EDATA, "cycle_registration must be linear or landmark, not \"%s\"", p->registration);
    p->landmark = !strcmp(p->registration, "landmark");
    if (p->landmark && !(0 < lm_mer && lm_mer < lm_br && lm_br < 100))
        return pl_fail(err, PL_EDATA, "cycle landmarks need 0 < cycle_landmark_mer_pct < cycle_landmark_br_pct < 100");
    /* Settings the leaves would refuse for every trial are refused once, here. */
    kin_filt *f = NULL;
    int frc = kin_filt_alloc(&f, (size_t)p->filter_order / 2, p->cutoff_hz, 4.0 * (p->cutoff_hz + 1.0),
                             KIN_FILT_CUTOFF_ZERO_LAG);
    kin_filt_free(f);
    if (frc)
        return pl_fail(err, PL_EDATA, "filter_cutoff_hz %g: %s", p->cutoff_hz, kin_filt_strerror(frc));
    if (p->spline) {
        double lam;
        if (kin_deriv_spline_lambda(p->spline_cutoff_hz, 4.0 * (p->spline_cutoff_hz + 1.0), &lam))
            return pl_fail(err, PL_EDATA, "deriv_spline_cutoff_hz must be positive, not %g", p->spline_cutoff_hz);
    }
    if ((rc = db_param_set_hash(db, p->param_hash, err)))
        return rc;
    p->version = pitchlab_version();
    return PL_OK;
}

/* ---- one trial's inputs and results ------------------------------------------------------ */

typedef struct ghjc_session {
    long long session_id;      /* 0: no session (no functional fit possible) */
    int functional;
    double centre[3];          /* in the cluster frame */
    long long trial_id;
    double rms, rcond;
    char note[300];
    char inputs_hash[33];      /* hash of the candidate trials' content hashes */
} ghjc_session;

typedef struct kin_job {
    /* identity and inputs (filled by the reader) */
    long long id;
    char *path;                /* owned */
    size_t n;                  /* frames */
    double rate;
    int is_pitch;
    int left;
    double throw_dir[3];
    char input_hash[33];
    double *mk[M_COUNT];       /* n x 3 each (NULL when absent), metres, NaN = missing */
    int has_fc_event, has_release;
    size_t fc_event_frame, release_frame;
    int no_cluster;            /* RSAA or RSPC absent: offset GHJC, whatever the session's fit */
    double *fz;                /* lead-foot plate vertical force, n_analog samples, or NULL */
    size_t n_analog, analog_per_frame;
    double mass_kg, height_m;  /* the pitcher's, NaN when not measured */
    double *grf[2];            /* lab GRF of the lead [0] and rear [1] plates, n_grf x 3, filtered, or NULL */
    long long grf_plate[2];    /* their FORCE_PLATFORM indices */
    size_t n_grf;
    double analog_rate;
    const ghjc_session *ghjc;  /* the session's fit (owned by the reader) */
    const kin_params *p;

    /* results (filled by compute_job) */
    int failed;
    char reason[512];
    int events_ok;
    char events_reason[300];
    kin_gap_stats gaps;        /* summed over markers */
    size_t frames_invalid;
    double L[8];
    double *q, *qd, *qdd, *omega;
    double *ghjc_path;         /* n x 3, lab */
    double ghjc_trunk[3];      /* trial mean in the trunk frame */
    unsigned char *valid;
    kin_event_set ev;
    double pct[KIN_EVENT_N];
    /* A markerless trial: the four points (segpose.h) of the throwing side's trunk, upper-arm,
     * forearm and hand poses, n x 12 each, and the pelvis origin (n x 3); all NULL otherwise. */
    double *pose[KIN_NSEG];
    double *pelvis;
    double *cycle;             /* cycle_points x 20 */
    double peak_ir, peak_elbow_ext;
    kin_foot_set foot;         /* FP10, FP100, PKH (found flags) */
    double foot_pct[KIN_FOOT_N];
    int has_lower;             /* a trial_lower_body row is stored */
    struct {
        int fp_is_fp100;
        size_t fp_frame;
        double stride, stride_angle, pelvis[3], sep_fp, sep_max, pelvis_vel_max, pelvis_to_torso_s;
        kin_lower_peaks peak[2];
        int has_peak[2];
        kin_com_result com;
    } lb;
} kin_job;

static void job_free(kin_job *j)
{
    if (!j)
        return;
    for (int m = 0; m < M_COUNT; m++)
        free(j->mk[m]);
    free(j->path);
    free(j->fz);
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
    free(j);
}

/* Marks the trial failed with a one-line reason; returns -1 (the "trial's own data" result). */
static int job_fail(kin_job *j, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int job_fail(kin_job *j, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    j->failed = 1;
    vsnprintf(j->reason, sizeof j->reason, fmt, ap);
    va_end(ap);
    return -1;
}

/* ---- the pure computation (worker threads) ----------------------------------------------- */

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

static void fill_markers(const kin_job *j, size_t i, kin_markers *m)
{
    get3(j->mk[M_C7], i, m->c7);
    get3(j->mk[M_T10], i, m->t10);
    get3(j->mk[M_CLAV], i, m->clav);
    get3(j->mk[M_STRN], i, m->strn);
    get3(j->mk[M_RSAA], i, m->rsaa);
    get3(j->mk[M_RSAC], i, m->rsac);
    get3(j->mk[M_RSPC], i, m->rspc);
    get3(j->mk[M_RELB], i, m->relb);
    get3(j->mk[M_REMP], i, m->remp);
    get3(j->mk[M_RWRA], i, m->rwra);
    get3(j->mk[M_RWRB], i, m->rwrb);
    get3(j->mk[M_RFIN], i, m->rfin);
}

/* A thread's workspaces: the filter designed for the last rate seen (designing one costs
 * more than filtering a trial) and the smoothing-spline workspace. */
typedef struct kin_ws {
    kin_filt *filt;
    double filt_rate;
    kin_deriv_ws *deriv;
    size_t deriv_n;
} kin_ws;

static void kin_ws_free(kin_ws *w)
{
    kin_filt_free(w->filt);
    kin_deriv_ws_free(w->deriv);
}

/* Checks raw data for absurd jumps, mirrors, fills gaps and filters every marker present.
 * Used for computed trials and for the GHJC fit trial alike. */
static int prepare_markers(kin_job *j, kin_ws *ws, char *why, size_t nwhy)
{
    const kin_params *p = j->p;
    const double jump2 = p->jump_max_m * p->jump_max_m;
    for (int m = 0; m < M_BALL1; m++) {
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
        kin_filt_free(ws->filt);
        ws->filt = NULL;
        rc = kin_filt_alloc(&ws->filt, (size_t)p->filter_order / 2, p->cutoff_hz, j->rate, KIN_FILT_CUTOFF_ZERO_LAG);
        if (rc) {
            snprintf(why, nwhy, "filter (cutoff %g Hz at %g Hz): %s", p->cutoff_hz, j->rate, kin_filt_strerror(rc));
            return -1;
        }
        ws->filt_rate = j->rate;
    }
    kin_filt *f = ws->filt;
    unsigned char *valid = malloc(j->n);
    if (!valid) {
        snprintf(why, nwhy, "out of memory");
        return -1;
    }
    for (int m = 0; m < M_COUNT && !rc; m++) {
        double *x = j->mk[m];
        if (!x)
            continue;
        if (j->left)
            kin_frames_mirror_points(x, j->n);
        for (size_t i = 0; i < j->n; i++)
            valid[i] = !isnan(x[3 * i]);
        kin_gap_stats gs;
        rc = kin_gap_fill_xyz(x, valid, j->n, p->max_gap, &gs);
        if (rc) {
            snprintf(why, nwhy, "gap fill of %s: %s", marker_names[m], kin_gap_strerror(rc));
            break;
        }
        if (m < M_BALL1) {
            j->gaps.gaps_filled += gs.gaps_filled;
            j->gaps.frames_filled += gs.frames_filled;
            j->gaps.gaps_left += gs.gaps_left;
            j->gaps.frames_left += gs.frames_left;
        }
        rc = kin_filt_run_xyz(f, x, valid, j->n, NULL);
        if (rc)
            snprintf(why, nwhy, "filter of %s: %s", marker_names[m], kin_filt_strerror(rc));
    }
    free(valid);
    return rc ? -1 : 0;
}

static int place_ghjc(const kin_job *j, const kin_markers *m, const double ejc[3], const kin_frame *trunk,
                      double ghjc[3])
{
    if (j->ghjc && j->ghjc->functional && !j->no_cluster) {
        kin_frame cl;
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

static void events_and_cycle(kin_job *j, const double *hand_end, const double *wjc, double *tmp)
{
    const kin_params *p = j->p;
    size_t n = j->n;
    kin_event_input in = {.n_frames = n, .rate_hz = j->rate};
    in.has_c3d_foot_contact = j->has_fc_event;
    in.c3d_foot_contact_frame = j->fc_event_frame;
    in.plate_fz = j->fz;
    in.n_analog = j->fz ? j->n_analog : 0;
    in.analog_per_frame = j->analog_per_frame;
    in.lead_heel = j->mk[M_LHEE];
    in.lead_toe = j->mk[M_LTOE];
    double *gh = column(j->q, KIN_NQ, 8, n, tmp);
    in.gh_axial = gh;
    in.ball1 = j->mk[M_BALL1];
    in.ball2 = j->mk[M_BALL2];
    in.hand_end = (in.ball1 || in.ball2) ? hand_end : NULL;
    in.has_c3d_release = j->has_release;
    in.c3d_release_frame = j->release_frame;
    in.wrist = wjc;
    int rc = kin_events_find(&in, &p->ev, &j->ev);
    if (rc) {
        const char *which = "FC";
        for (int e = 0; e < KIN_EVENT_N; e++)
            if (!j->ev.ev[e].found) {
                which = kin_event_name((kin_event_id)e);
                break;
            }
        snprintf(j->events_reason, sizeof j->events_reason, "%s not found: %s", which, kin_event_strerror(rc));
        return;
    }
    kin_cycle_events ce = {j->ev.ev[KIN_EVENT_FC].frame, j->ev.ev[KIN_EVENT_MER].frame,
                           j->ev.ev[KIN_EVENT_BR].frame, j->ev.ev[KIN_EVENT_MIR].frame};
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
    j->pct[KIN_EVENT_FC] = 0;
    j->pct[KIN_EVENT_MER] = pm;
    j->pct[KIN_EVENT_BR] = pb;
    j->pct[KIN_EVENT_MIR] = 100;
    size_t np = p->cycle_points;
    j->cycle = malloc(np * 2 * KIN_NANG * sizeof *j->cycle);
    double *out = malloc(np * sizeof *out);
    if (!j->cycle || !out) {
        free(out);
        snprintf(j->events_reason, sizeof j->events_reason, "out of memory for the pitch cycle");
        return;
    }
    for (int s = 0; s < 2 * KIN_NANG; s++) {
        const double *src = s < KIN_NANG ? j->q : j->qd;
        double *x = column(src, KIN_NQ, 3 + (size_t)(s % KIN_NANG), n, tmp);
        rc = p->landmark ? kin_cycle_register(x, n, &ce, pm, pb, out, np) : kin_cycle_normalise(x, n, &ce, out, np);
        if (rc) {
            free(out);
            snprintf(j->events_reason, sizeof j->events_reason, "pitch cycle: %s", kin_cycle_strerror(rc));
            return;
        }
        for (size_t k = 0; k < np; k++)
            j->cycle[k * 2 * KIN_NANG + (size_t)s] = out[k];
    }
    free(out);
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
static int prepare_poses(kin_job *j, kin_ws *ws, char *why, size_t nwhy)
{
    const kin_params *p = j->p;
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
            kin_gap_stats gs;
            int e = kin_gap_fill_xyz(x, valid, n, p->max_gap, &gs);
            if (!e)
                e = kin_filt_run_xyz(ws->filt, x, valid, n, NULL);
            if (e) {
                snprintf(why, nwhy, "smoothing the segment poses: %s", kin_filt_strerror(e));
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

/* Frame i's segments from the poses; the GHJC is the upper-arm pose's origin. */
static int pose_segments(const kin_job *j, size_t i, const kin_frames_tol *tol, kin_segments *seg, double ghjc[3])
{
    kin_frame f[KIN_NSEG];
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
static void lower_body(kin_job *j)
{
    const kin_params *p = j->p;
    size_t fc = j->ev.ev[KIN_EVENT_FC].frame, br = j->ev.ev[KIN_EVENT_BR].frame, mir = j->ev.ev[KIN_EVENT_MIR].frame;
    kin_foot_input fi = {.n_frames = j->n, .rate_hz = j->rate, .plate_fz = j->fz, .n_analog = j->fz ? j->n_analog : 0,
                         .analog_per_frame = j->analog_per_frame, .body_weight_n = j->mass_kg * p->gravity,
                         .lead_knee = j->mk[M_LKNE], .lead_ankle = j->mk[M_LANK], .pkh_last_frame = fc};
    if (kin_foot_events_find(&fi, &j->foot))
        memset(&j->foot, 0, sizeof j->foot);
    for (int e = 0; e < KIN_FOOT_N; e++)
        j->foot_pct[e] = 100.0 * ((double)j->foot.ev[e].frame - (double)fc) / (double)(mir - fc);
    int pelvis = j->mk[M_LASI] && j->mk[M_RASI] && j->mk[M_LPSI] && j->mk[M_RPSI];
    int ankles = j->mk[M_LANK] && j->mk[M_RANK];
    if (!j->grf[0] && !pelvis && !ankles)
        return;
    j->has_lower = 1;
    j->lb.fp_is_fp100 = j->foot.ev[KIN_FOOT_FP100].found;
    size_t fp = j->lb.fp_frame = j->lb.fp_is_fp100 ? j->foot.ev[KIN_FOOT_FP100].frame : fc;
    j->lb.stride = j->lb.stride_angle = NAN;
    double r[3], l[3];
    get3(j->mk[M_RANK], fp, r);
    get3(j->mk[M_LANK], fp, l);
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
        kin_frame pf;
        get3(j->mk[M_LASI], i, la);
        get3(j->mk[M_RASI], i, ra);
        get3(j->mk[M_LPSI], i, lp);
        get3(j->mk[M_RPSI], i, rp);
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
        .n = j->n, .rate_hz = j->rate, .lasi = m[M_LASI], .rasi = m[M_RASI], .lpsi = m[M_LPSI], .rpsi = m[M_RPSI],
        .lthi = m[M_LTHI], .lkne = m[M_LKNE], .ltib = m[M_LTIB], .lank = m[M_LANK], .lhee = m[M_LHEE], .ltoe = m[M_LTOE],
        .rthi = m[M_RTHI], .rkne = m[M_RKNE], .rtib = m[M_RTIB], .rank = m[M_RANK], .rhee = m[M_RHEE], .rtoe = m[M_RTOE],
        .lfhd = m[M_LFHD], .rfhd = m[M_RFHD], .lbhd = m[M_LBHD], .rbhd = m[M_RBHD], .c7 = m[M_C7], .t10 = m[M_T10],
        .clav = m[M_CLAV], .ghjc = j->ghjc_path, .relb = m[M_RELB], .remp = m[M_REMP], .rwra = m[M_RWRA],
        .rwrb = m[M_RWRB], .rfin = m[M_RFIN], .lsho = m[M_LSHO], .lelb = m[M_LELB], .lwra = m[M_LWRA],
        .lwrb = m[M_LWRB], .lfin = m[M_LFIN], .trunk_rotation = j->q + 5, .rot_stride = KIN_NQ,
        .throw_dir = j->throw_dir, .fp = fp, .br = br, .mir = mir,
        .pkh = j->foot.ev[KIN_FOOT_PKH].found ? j->foot.ev[KIN_FOOT_PKH].frame : (size_t)-1};
    if (kin_com_run(&ct, &p->com, &j->lb.com))
        kin_com_result_nan(&j->lb.com);
}

/* Everything of one trial that needs no database.  Sets j->failed and j->reason when the
 * trial cannot be computed. */
static void compute_job(kin_job *j, kin_ws *ws)
{
    const kin_params *p = j->p;
    size_t n = j->n;
    char why[400];
    if (prepare_markers(j, ws, why, sizeof why) || (j->pose[0] && prepare_poses(j, ws, why, sizeof why))) {
        job_fail(j, "%s", why);
        return;
    }
    double *R = malloc(n * KIN_NSEG * 9 * sizeof *R);
    double *ghjc = j->ghjc_path = malloc(n * 3 * sizeof *ghjc);
    kin_frame *trunks = malloc(n * sizeof *trunks);
    double *hand_end = malloc(n * 3 * sizeof *hand_end);
    double *wjc = malloc(n * 3 * sizeof *wjc);
    double *tmp = malloc(n * sizeof *tmp);
    double *tmp2 = malloc(n * sizeof *tmp2);
    double *tmp3 = malloc(n * sizeof *tmp3);
    double *om = malloc(n * 3 * sizeof *om);
    kin_markers *mk = malloc(n * sizeof *mk);
    kin_segments *seg = malloc(n * sizeof *seg);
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
        kin_frame trunk;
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
        else if (!j->pose[0] && (src = kin_frames_build(&mk[i], &ghjc[3 * i], &tol, &seg[i])))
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

/* ---- reading a trial (calling thread) ---------------------------------------------------- */

typedef struct stmts {
    sqlite3_stmt *markers, *map, *events, *plates, *cal, *analog, *cand, *ins_kin, *ins_ev, *ins_cyc;
    sqlite3_stmt *poses;
    sqlite3_stmt *grf_plates, *ins_lb;
    sqlite3_stmt *del[KIN_MAX_DELETES]; /* the statements of kin_delete.sql */
    size_t n_del;
} stmts;

static int prep(sqlite3 *db, const char *name, sqlite3_stmt **st, pl_err *err)
{
    const char *sql = db_query_text(name);
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    return db_prepare(db, sql, st, err);
}

static int stmts_open(sqlite3 *db, stmts *s, pl_err *err)
{
    memset(s, 0, sizeof *s);
    int rc = prep(db, "sql/queries/kin_markers.sql", &s->markers, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_marker_map.sql", &s->map, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_c3d_events.sql", &s->events, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_plate_channels.sql", &s->plates, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_cal_matrix.sql", &s->cal, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_analog.sql", &s->analog, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_ghjc_candidates.sql", &s->cand, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_insert_kinematics.sql", &s->ins_kin, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_insert_event.sql", &s->ins_ev, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_insert_cycle.sql", &s->ins_cyc, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_poses.sql", &s->poses, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_plates.sql", &s->grf_plates, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_insert_lower_body.sql", &s->ins_lb, err);
    /* kin_delete.sql holds several statements; each is prepared once, not once per trial. */
    const char *tail = rc ? NULL : db_query_text("sql/queries/kin_delete.sql");
    if (!rc && !tail)
        rc = pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/kin_delete.sql");
    while (!rc && tail && *tail) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(db, tail, -1, &st, &tail) != SQLITE_OK)
            rc = db_fail(db, "sql/queries/kin_delete.sql", err);
        else if (st && s->n_del == KIN_MAX_DELETES)
            rc = pl_fail(err, PL_EDB, "sql/queries/kin_delete.sql has more than %d statements", KIN_MAX_DELETES);
        if (st && !rc)
            s->del[s->n_del++] = st;
        else
            sqlite3_finalize(st);
    }
    return rc;
}

static void stmts_close(stmts *s)
{
    sqlite3_finalize(s->markers);
    sqlite3_finalize(s->map);
    sqlite3_finalize(s->events);
    sqlite3_finalize(s->plates);
    sqlite3_finalize(s->cal);
    sqlite3_finalize(s->analog);
    sqlite3_finalize(s->cand);
    sqlite3_finalize(s->ins_kin);
    sqlite3_finalize(s->ins_ev);
    sqlite3_finalize(s->ins_cyc);
    sqlite3_finalize(s->poses);
    sqlite3_finalize(s->grf_plates);
    sqlite3_finalize(s->ins_lb);
    for (size_t k = 0; k < s->n_del; k++)
        sqlite3_finalize(s->del[k]);
}

/* The trial row as kin_trials.sql selects it. */
typedef struct trial_row {
    long long id, session_id, map_id;
    char *path;
    char content_hash[40], kind[16], throws[4], dir[4], stored_hash[40];
    long long frames;
    double rate, analog_rate;
    double mass_kg, height_m;  /* NaN when not measured */
} trial_row;

/* The session's marker map (NULL when it has none: the import-time model names apply). */
static int load_map(stmts *s, long long map_id, names_map **out, sbuf *text, pl_err *err)
{
    *out = NULL;
    if (!map_id)
        return PL_OK;
    if (names_map_alloc(out))
        return pl_fail(err, PL_ENOMEM, "out of memory for a marker map");
    sqlite3_bind_int64(s->map, 1, map_id);
    int rc = PL_OK;
    while (!rc && sqlite3_step(s->map) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(s->map, 0);
        const char *model = (const char *)sqlite3_column_text(s->map, 1);
        names_error ne;
        if (names_map_set(*out, label, model, &ne))
            rc = pl_fail(err, PL_EDATA, "marker map %lld: %s", map_id, ne.message);
        if (text)
            sbuf_addf(text, "%s=%s;", label ? label : "", model ? model : "");
    }
    sqlite3_reset(s->map);
    return rc;
}

/* Reads the markers of trial `id` into j->mk by model name.  Returns -1 with j->reason for a
 * trial that cannot be computed, 0 on success, a pl_code for database trouble. */
static int load_markers(stmts *s, long long id, const names_map *map, kin_job *j, pl_err *err)
{
    sqlite3_stmt *st = s->markers;
    sqlite3_bind_int64(st, 1, id);
    const char *owner[M_COUNT] = {0};
    char owner_buf[M_COUNT][64];
    int rc = 0, r;
    while (rc == 0 && (r = sqlite3_step(st)) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(st, 0);
        const char *model = (const char *)sqlite3_column_text(st, 1);
        if (map) {
            if (names_map_lookup(map, label, j->left ? NAMES_LEFT : NAMES_RIGHT, &model) != NAMES_OK)
                model = NULL;
        } else if (model && j->left) {
            model = names_model_mirror(model);
        }
        if (!model)
            continue;
        int m = -1;
        for (int k = 0; k < M_COUNT; k++)
            if (!strcmp(model, marker_names[k]))
                m = k;
        if (m < 0)
            continue;
        if (owner[m]) {
            rc = job_fail(j, "markers %s and %s both map to %s", owner[m], label, marker_names[m]);
            break;
        }
        snprintf(owner_buf[m], sizeof owner_buf[m], "%s", label);
        owner[m] = owner_buf[m];
        size_t count = db_column_series_count(st, 2, 4);
        if (count != j->n * 4) {
            rc = job_fail(j, "marker %s holds samples of another length than %zu frames", label, j->n);
            break;
        }
        float *b = malloc((j->n ? j->n : 1) * 4 * sizeof *b);
        j->mk[m] = malloc(j->n * 3 * sizeof(double));
        if (!j->mk[m] || !b) {
            free(b);
            rc = pl_fail(err, PL_ENOMEM, "out of memory for markers");
            break;
        }
        int brc = db_column_series_f32(st, 2, j->n * 4, b);
        if (brc) {
            free(b);
            rc = job_fail(j, "marker %s: %s", label, blob_strerror(brc));
            break;
        }
        for (size_t i = 0; i < j->n; i++) {
            int missing = b[4 * i + 3] < 0;
            for (int k = 0; k < 3; k++)
                j->mk[m][3 * i + (size_t)k] = missing ? NAN : b[4 * i + (size_t)k];
        }
        free(b);
    }
    sqlite3_reset(st);
    if (rc)
        return rc;
    char missing[128] = "", needs[360] = "";
    for (int m = 0; m < KIN_NREQ; m++)
        if (!j->mk[m] && m != M_RSAA && m != M_RSPC) {
            size_t len = strlen(missing);
            snprintf(missing + len, sizeof missing - len, "%s%s", len ? ", " : "", marker_names[m]);
        }
    for (size_t g = 0; missing[0] && g < sizeof marker_needs / sizeof marker_needs[0]; g++) {
        int lacks = 0;
        char list[64] = "";
        for (int k = 0; k < 4 && marker_needs[g].marker[k] >= 0; k++) {
            int m = marker_needs[g].marker[k];
            lacks |= !j->mk[m];
            size_t len = strlen(list);
            snprintf(list + len, sizeof list - len, "%s%s", len ? " " : "", marker_names[m]);
        }
        size_t len = strlen(needs);
        if (lacks)
            snprintf(needs + len, sizeof needs - len, "%s no %s (from %s)", len ? "," : ":", marker_needs[g].what, list);
    }
    if (missing[0])
        return job_fail(j, "missing marker(s) %s (%s)%s", missing,
                        map ? "the session's marker map does not name them" : "built-in marker names", needs);
    j->no_cluster = !j->mk[M_RSAA] || !j->mk[M_RSPC];
    return 0;
}

/* C3D events of the lead side's foot contact and of the release. */
static void load_events(stmts *s, kin_job *j)
{
    sqlite3_stmt *st = s->events;
    sqlite3_bind_int64(st, 1, j->id);
    const char *lead = j->left ? "Right" : "Left";
    while (sqlite3_step(st) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(st, 0);
        const char *ctx = (const char *)sqlite3_column_text(st, 1);
        long long f = sqlite3_column_int64(st, 2);
        kin_c3d_label_kind kind;
        if (f < 0 || (size_t)f >= j->n || kin_event_c3d_label(label, ctx, lead, &kind))
            continue;
        if (kind == KIN_C3D_LABEL_FOOT_CONTACT && !j->has_fc_event) {
            j->has_fc_event = 1;
            j->fc_event_frame = (size_t)f;
        } else if (kind == KIN_C3D_LABEL_RELEASE && !j->has_release) {
            j->has_release = 1;
            j->release_frame = (size_t)f;
        }
    }
    sqlite3_reset(st);
}

/* A trial without the markers MODEL.md 2 needs: its segment poses (013_poses.sql), when the
 * throwing side's trunk, upper arm, forearm and hand are all there.  Returns 0 with j->pose
 * filled (and the markers' failure cleared), -1 leaving the failure as it is when the poses
 * are not there, a pl_code for memory trouble.  The lead foot's and toes' pose origins stand
 * in for the heel and toe markers of the foot-contact search when those are absent. */
static int load_poses(stmts *s, kin_job *j, pl_err *err)
{
    const kin_segpose_map *m = &j->p->pose_map;
    const int arm = j->left ? KIN_SP_L_UPPER_ARM : KIN_SP_R_UPPER_ARM;
    const int want[KIN_NSEG] = {KIN_SP_TRUNK, arm, arm + 1, arm + 2};
    const int foot = j->left ? KIN_SP_R_FOOT : KIN_SP_L_FOOT;
    size_t n = j->n;
    double *got[KIN_NSEG + 3] = {0}; /* the four segments, pelvis, lead foot, lead toes (origins) */
    const int slot_seg[KIN_NSEG + 3] = {want[0], want[1], want[2], want[3], KIN_SP_PELVIS, foot, foot + 1};
    sqlite3_stmt *st = s->poses;
    sqlite3_bind_int64(st, 1, j->id);
    int rc = 0;
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(st, 0);
        if (!label || db_column_series_count(st, 1, 4) != n * 13)
            continue;
        float *b = malloc((n ? n : 1) * 13 * sizeof *b);
        if (!b) {
            rc = pl_fail(err, PL_ENOMEM, "out of memory for segment poses");
            break;
        }
        if (db_column_series_f32(st, 1, n * 13, b) != BLOB_OK) {
            free(b);
            continue;
        }
        for (int k = 0; k < KIN_NSEG + 3; k++) {
            if (got[k] || !m->label[slot_seg[k]][0] || strcmp(label, m->label[slot_seg[k]]))
                continue;
            size_t stride = k < KIN_NSEG ? 12 : 3;
            got[k] = malloc(n * stride * sizeof(double));
            if (!got[k]) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for segment poses");
                break;
            }
            for (size_t i = 0; i < n; i++) {
                double pose[12];
                for (int v = 0; v < 12; v++)
                    pose[v] = b[13 * i + (size_t)v];
                kin_frame fr;
                int ok = b[13 * i + 12] >= 0 && kin_segpose_frame(pose, m->axes, &fr) == 0;
                if (k < KIN_NSEG) {
                    if (ok)
                        kin_segpose_points(&fr, &got[k][12 * i]);
                    else
                        for (int v = 0; v < 12; v++)
                            got[k][12 * i + (size_t)v] = NAN;
                } else {
                    for (int v = 0; v < 3; v++)
                        got[k][3 * i + (size_t)v] = ok ? pose[9 + v] : NAN;
                }
            }
        }
        free(b);
    }
    sqlite3_reset(st);
    int complete = !rc;
    for (int k = 0; k < KIN_NSEG; k++)
        complete = complete && got[k];
    if (!complete) {
        for (int k = 0; k < KIN_NSEG + 3; k++)
            free(got[k]);
        return rc ? rc : -1;
    }
    for (int k = 0; k < KIN_NSEG; k++)
        j->pose[k] = got[k];
    j->pelvis = got[KIN_NSEG];
    if (!j->mk[M_LHEE]) {
        j->mk[M_LHEE] = got[KIN_NSEG + 1];
        got[KIN_NSEG + 1] = NULL;
    }
    if (!j->mk[M_LTOE]) {
        j->mk[M_LTOE] = got[KIN_NSEG + 2];
        got[KIN_NSEG + 2] = NULL;
    }
    free(got[KIN_NSEG + 1]);
    free(got[KIN_NSEG + 2]);
    j->failed = 0;
    j->reason[0] = '\0';
    return 0;
}

static double *load_channel(stmts *s, long long trial, long long chan1, size_t *n)
{
    sqlite3_stmt *st = s->analog;
    sqlite3_bind_int64(st, 1, trial);
    sqlite3_bind_int64(st, 2, chan1 - 1);
    double *v = NULL;
    if (sqlite3_step(st) == SQLITE_ROW) {
        size_t ns = (size_t)sqlite3_column_int64(st, 0);
        if (ns > 0 && (v = malloc(ns * sizeof *v))) {
            if (db_column_series(st, 1, ns, v) == BLOB_OK) {
                *n = ns;
            } else {
                free(v);
                v = NULL;
            }
        }
    }
    sqlite3_reset(st);
    return v;
}

/* The vertical force of one plate: channel Fz (position 2) of types 1, 2 and 4 (through the
 * calibration matrix's Fz row for type 4), the sum of fz1..fz4 (positions 4-7) for type 3. */
static double *plate_fz(stmts *s, long long trial, int type, const long long *chan, size_t nchan, const char *cal,
                        size_t *n)
{
    double w[8] = {0};
    if ((type == 1 || type == 2) && nchan >= 3) {
        w[2] = 1;
    } else if (type == 3 && nchan >= 8) {
        w[4] = w[5] = w[6] = w[7] = 1;
    } else if (type == 4 && nchan >= 6) {
        w[2] = 1;
        if (cal) {
            /* The Fz row of the matrix, whose rows C3D pads to the file's largest plate. */
            double cv[KIN_MAX_CAL] = {0};
            size_t ncv = 0;
            sqlite3_bind_text(s->cal, 1, cal, -1, SQLITE_STATIC);
            while (sqlite3_step(s->cal) == SQLITE_ROW) {
                long long k = sqlite3_column_int64(s->cal, 0);
                if (k >= 0 && k < KIN_MAX_CAL) {
                    cv[k] = sqlite3_column_double(s->cal, 1);
                    ncv = (size_t)k + 1 > ncv ? (size_t)k + 1 : ncv;
                }
            }
            sqlite3_reset(s->cal);
            size_t cols = kin_lower_cal_columns(ncv, nchan);
            for (size_t c = 0; cols && c < nchan && c < 8; c++)
                w[c] = cv[2 * cols + c];
        }
    } else {
        return NULL;
    }
    double *fz = NULL;
    size_t nfz = 0;
    for (size_t c = 0; c < nchan && c < 8; c++) {
        if (w[c] == 0)
            continue;
        size_t nc = 0;
        double *v = load_channel(s, trial, chan[c], &nc);
        if (!v || (fz && nc != nfz)) {
            free(v);
            free(fz);
            return NULL;
        }
        if (!fz) {
            fz = calloc(nc, sizeof *fz);
            nfz = nc;
            if (!fz) {
                free(v);
                return NULL;
            }
        }
        for (size_t k = 0; k < nc; k++)
            fz[k] += w[c] * v[k];
        free(v);
    }
    *n = nfz;
    return fz;
}

/* The lead-foot plate: of the plates whose |Fz| ever exceeds the threshold, the one loaded
 * last (the rear foot stands on its plate from the start; the lead foot lands later). */
static void load_plates(stmts *s, kin_job *j, double analog_rate)
{
    if (!(analog_rate > 0) || !(j->rate > 0))
        return;
    double ratio = analog_rate / j->rate;
    size_t apf = (size_t)llround(ratio);
    if (apf < 1 || fabs(ratio - (double)apf) > 1e-6 * ratio)
        return;
    sqlite3_stmt *st = s->plates;
    sqlite3_bind_int64(st, 1, j->id);
    long long chans[16];
    size_t nchan = 0;
    long long plate = -1;
    int type = 0;
    char *cal = NULL;
    size_t best_onset = 0;
    int more = 1;
    while (more) {
        int r = sqlite3_step(st);
        long long idx = r == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -2;
        if (idx != plate && plate >= 0) {
            size_t nf = 0;
            double *fz = plate_fz(s, j->id, type, chans, nchan, cal, &nf);
            size_t onset = 0;
            int crosses = 0;
            for (size_t k = 0; fz && k < nf; k++)
                if (fabs(fz[k]) > j->p->ev.fc_force_threshold_n) {
                    onset = k;
                    crosses = 1;
                    break;
                }
            if (fz && (!j->fz || (crosses && onset >= best_onset))) {
                free(j->fz);
                j->fz = fz;
                j->n_analog = nf;
                j->analog_per_frame = apf;
                best_onset = crosses ? onset : 0;
            } else {
                free(fz);
            }
            nchan = 0;
            free(cal);
            cal = NULL;
        }
        if (r != SQLITE_ROW) {
            more = 0;
            continue;
        }
        plate = idx;
        type = sqlite3_column_int(st, 1);
        if (!cal && sqlite3_column_type(st, 4) == SQLITE_TEXT)
            cal = strdup((const char *)sqlite3_column_text(st, 4));
        if (nchan < 16)
            chans[nchan++] = sqlite3_column_int64(st, 3);
    }
    free(cal);
    sqlite3_reset(st);
}

/* The numbers of a JSON array (nested or not) in order, at most cap; returns the count. */
static size_t json_numbers(const char *t, double *out, size_t cap)
{
    size_t n = 0;
    while (t && *t && n < cap) {
        if ((*t >= '0' && *t <= '9') || *t == '-' || *t == '+' || *t == '.') {
            char *end;
            double v = strtod(t, &end);
            if (end == t) {
                t++;
                continue;
            }
            out[n++] = v;
            t = end;
        } else {
            t++;
        }
    }
    return n;
}

/* The ground reaction force on the lead and rear feet (kin/lower.h): every plate's lab force
 * (mirrored for a left-hander), the plate loaded last past fc_force_threshold_n under the
 * lead foot and the one loaded first under the rear foot, each low-passed at
 * grf_filter_cutoff_hz.  A plate that cannot be read is left out. */
static void load_grf(stmts *s, kin_job *j, double analog_rate)
{
    if (!(analog_rate > 0))
        return;
    sqlite3_stmt *st = s->grf_plates;
    sqlite3_bind_int64(st, 1, j->id);
    size_t onset[2] = {0, 0};
    while (sqlite3_step(st) == SQLITE_ROW) {
        long long idx = sqlite3_column_int64(st, 0);
        int type = sqlite3_column_int(st, 1);
        double chn[16], corners[12], cal[KIN_MAX_CAL];
        size_t nch = json_numbers((const char *)sqlite3_column_text(st, 2), chn, 16);
        size_t nco = json_numbers((const char *)sqlite3_column_text(st, 3), corners, 12);
        size_t ncal = json_numbers((const char *)sqlite3_column_text(st, 4), cal, KIN_MAX_CAL);
        if (nco != 12 || nch == 0)
            continue;
        double *ch[16] = {0}, *grf = NULL;
        size_t n = 0, ok = 1;
        for (size_t c = 0; c < nch && ok; c++) {
            size_t nc = 0;
            ch[c] = load_channel(s, j->id, (long long)chn[c], &nc);
            ok = ch[c] && (c == 0 || nc == n);
            n = nc;
        }
        if (ok && (grf = malloc(n * 3 * sizeof *grf)) &&
            kin_lower_plate_grf(type, (const double *const *)ch, nch, n, cal, ncal, corners, grf) == KIN_LOWER_OK) {
            size_t first = n;
            for (size_t k = 0; k < n; k++) {
                if (j->left)
                    grf[3 * k + 1] = -grf[3 * k + 1];
                if (first == n && grf[3 * k + 2] > j->p->ev.fc_force_threshold_n)
                    first = k;
            }
            if (first < n && (!j->grf[0] || first >= onset[0])) {
                /* The lead plate so far becomes the rear candidate if it was loaded first. */
                if (j->grf[0] && (!j->grf[1] || onset[0] < onset[1])) {
                    free(j->grf[1]);
                    j->grf[1] = j->grf[0];
                    j->grf_plate[1] = j->grf_plate[0];
                    onset[1] = onset[0];
                } else {
                    free(j->grf[0]);
                }
                j->grf[0] = grf;
                j->grf_plate[0] = idx;
                onset[0] = first;
                j->n_grf = n;
                grf = NULL;
            } else if (first < n && n == j->n_grf && (!j->grf[1] || first < onset[1])) {
                free(j->grf[1]);
                j->grf[1] = grf;
                j->grf_plate[1] = idx;
                onset[1] = first;
                grf = NULL;
            }
        }
        free(grf);
        for (size_t c = 0; c < nch; c++)
            free(ch[c]);
    }
    sqlite3_reset(st);
    if (j->grf[1] && j->n_grf == 0) {
        free(j->grf[1]);
        j->grf[1] = NULL;
    }
    j->analog_rate = analog_rate;
    kin_filt *f = NULL;
    if (j->grf[0] && kin_filt_alloc(&f, (size_t)j->p->filter_order / 2, j->p->grf_cutoff_hz, analog_rate,
                                    KIN_FILT_CUTOFF_ZERO_LAG) == 0) {
        for (int k = 0; k < 2; k++)
            if (j->grf[k] && kin_filt_run_xyz(f, j->grf[k], NULL, j->n_grf, NULL)) {
                free(j->grf[k]);
                j->grf[k] = NULL;
            }
    } else {
        /* A cutoff the analog rate cannot carry: no filtered force, no peaks. */
        for (int k = 0; k < 2; k++) {
            free(j->grf[k]);
            j->grf[k] = NULL;
        }
    }
    kin_filt_free(f);
}

static void parse_dir(const char *d, int left, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    int axis = d[1] == 'Y' ? 1 : 0;
    out[axis] = d[0] == '-' ? -1.0 : 1.0;
    if (left)
        out[1] = -out[1];
}

/* Builds a job for trial row t.  Returns 0 with the job in *out (its failed flag set when the
 * trial's own data make it fail), or a pl_code for database or memory trouble. */
static int load_job(stmts *s, const trial_row *t, const kin_params *p, const names_map *map, const ghjc_session *g,
                    const char *input_hash, kin_job **out, pl_err *err)
{
    kin_job *j = calloc(1, sizeof *j);
    *out = j;
    if (!j)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    j->id = t->id;
    j->p = p;
    j->ghjc = g;
    j->rate = t->rate;
    j->is_pitch = !strcmp(t->kind, "pitch");
    j->left = !strcmp(t->throws, "L");
    parse_dir(t->dir, j->left, j->throw_dir);
    snprintf(j->input_hash, sizeof j->input_hash, "%s", input_hash);
    if (t->frames < 3 || (unsigned long long)t->frames > KIN_MAX_FRAMES) {
        job_fail(j, "%lld frames: too %s to compute", t->frames, t->frames < 3 ? "few" : "many");
        return 0;
    }
    if (!(t->rate > 0)) {
        job_fail(j, "no point rate (%g Hz)", t->rate);
        return 0;
    }
    j->n = (size_t)t->frames;
    int rc = load_markers(s, t->id, map, j, err);
    if (rc > 0)
        return rc;
    if (rc < 0 && (rc = load_poses(s, j, err)) > 0)
        return rc;
    if (rc < 0)
        return 0;
    j->mass_kg = t->mass_kg;
    j->height_m = t->height_m;
    if (j->is_pitch) {
        load_events(s, j);
        load_plates(s, j, t->analog_rate);
        load_grf(s, j, t->analog_rate);
    }
    return 0;
}

/* The pose_ parameters of 013_poses.sql. */
static int load_pose_params(sqlite3 *db, kin_params *p, pl_err *err)
{
    char labels[1024], axes[64], why[200];
    int rc = db_param_text(db, "pose_labels", labels, sizeof labels, err);
    if (!rc)
        rc = db_param_text(db, "pose_axes", axes, sizeof axes, err);
    if (rc)
        return pl_fail(err, PL_EDATA, "model parameters pose_labels and pose_axes are needed (text values)");
    if (kin_segpose_map_parse(labels, axes, &p->pose_map, why, sizeof why))
        return pl_fail(err, PL_EDATA, "%s", why);
    static const char *const names[5] = {"pose_trunk_length_m", "pose_trunk_radius_m", "pose_elbow_radius_m",
                                         "pose_wrist_radius_m", "pose_hand_length_m"};
    double v[5];
    for (int k = 0; k < 5; k++) {
        if ((rc = param_num(db, names[k], &v[k], err)))
            return rc;
        if (!(v[k] > 0))
            return pl_fail(err, PL_EDATA, "model parameter %s must be positive, not %g", names[k], v[k]);
    }
    p->pose_dims = (kin_segpose_dims){v[0], v[1], v[2], v[3], v[4]};
    return PL_OK;
}

/* ---- the session's functional GHJC -------------------------------------------------------- */

static int fit_session(stmts *s, long long session_id, const trial_row *t, const kin_params *p,
                       const names_map *map, ghjc_session *g, pl_err *err)
{
    memset(g, 0, sizeof *g);
    g->session_id = session_id;
    sbuf hs;
    sbuf_init(&hs);
    enum { MAX_CANDIDATES = 32 };
    long long ids[MAX_CANDIDATES], frames[MAX_CANDIDATES];
    double rates[MAX_CANDIDATES];
    size_t n = 0;
    if (session_id) {
        sqlite3_bind_int64(s->cand, 1, session_id);
        while (sqlite3_step(s->cand) == SQLITE_ROW) {
            if (n < MAX_CANDIDATES) {
                ids[n] = sqlite3_column_int64(s->cand, 0);
                frames[n] = sqlite3_column_int64(s->cand, 2);
                rates[n++] = sqlite3_column_double(s->cand, 3);
            }
            sbuf_addf(&hs, "%s;", (const char *)sqlite3_column_text(s->cand, 1));
        }
        sqlite3_reset(s->cand);
    }
    hash128_hex(sbuf_str(&hs), hs.len, g->inputs_hash);
    sbuf_free(&hs);
    for (size_t c = 0; c < n; c++) {
        trial_row ct = *t;
        ct.frames = frames[c];
        ct.rate = rates[c];
        ct.id = ids[c];
        snprintf(ct.kind, sizeof ct.kind, "rom"); /* no events are needed for the fit */
        kin_job *j = NULL;
        int rc = load_job(s, &ct, p, map, NULL, "", &j, err);
        if (rc) {
            job_free(j);
            return rc;
        }
        char why[sizeof j->reason] = "";
        kin_ws ws = {0};
        int prc = j->failed ? -1 : j->no_cluster ? 1 : prepare_markers(j, &ws, why, sizeof why);
        if (prc == 1)
            snprintf(why, sizeof why, "no shoulder cluster (RSAA, RSPC) for the functional fit");
        kin_ws_free(&ws);
        if (prc == 0) {
            double *ejc = malloc(j->n * 3 * sizeof *ejc);
            if (!ejc) {
                job_free(j);
                return pl_fail(err, PL_ENOMEM, "out of memory");
            }
            const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
            for (size_t i = 0; i < j->n; i++) {
                kin_markers m;
                double w[3];
                fill_markers(j, i, &m);
                if (kin_frames_joint_centres(&m, &tol, &ejc[3 * i], w))
                    ejc[3 * i] = ejc[3 * i + 1] = ejc[3 * i + 2] = NAN;
            }
            kin_ghjc_fit fit;
            int frc = kin_ghjc_functional(j->mk[M_RSAA], j->mk[M_RSAC], j->mk[M_RSPC], ejc, j->n, &p->ghjc_opts, &fit);
            free(ejc);
            if (frc == 0) {
                g->functional = 1;
                memcpy(g->centre, fit.centre, sizeof g->centre);
                g->trial_id = ids[c];
                g->rms = fit.rms;
                g->rcond = fit.rcond;
                job_free(j);
                return PL_OK;
            }
            snprintf(why, sizeof why, "%s", kin_ghjc_strerror(frc));
        } else if (j->failed) {
            snprintf(why, sizeof why, "%s", j->reason);
        }
        size_t len = strlen(g->note);
        snprintf(g->note + len, sizeof g->note - len, "%strial %lld: %s", len ? "; " : "", ids[c], why);
        job_free(j);
    }
    return PL_OK;
}

/* ---- storing a job (calling thread) --------------------------------------------------------- */

/* Binds n = frames x columns doubles as a stored series (blob.h); NULL when v is NULL. */
static int bind_doubles(sqlite3_stmt *st, int i, const double *v, size_t n, size_t columns)
{
    return v ? db_bind_series(st, i, v, n, columns) : sqlite3_bind_null(st, i);
}

/* Stores job j in one transaction.  With recheck (kin_stored.sql; NULL under --force), a
 * trial whose stored input hash already equals j's, stored meanwhile by another pitchlab, is
 * left as it is and *skipped set: the check runs inside the write transaction, so of two
 * processes computing the same trial exactly one stores it. */
static int store_job(sqlite3 *db, stmts *s, const kin_job *j, const kin_params *p, sqlite3_stmt *recheck, int *skipped,
                     pl_err *err)
{
    char now[32];
    db_now(now, sizeof now);
    *skipped = 0;
    int rc = db_begin(db, err);
    if (rc)
        return rc;
    if (recheck) {
        sqlite3_bind_int64(recheck, 1, j->id);
        int r = sqlite3_step(recheck);
        const char *h = r == SQLITE_ROW ? (const char *)sqlite3_column_text(recheck, 0) : NULL;
        *skipped = h && !strcmp(h, j->input_hash);
        if (r != SQLITE_ROW && r != SQLITE_DONE)
            rc = db_fail(db, "reading stored kinematics", err);
        sqlite3_reset(recheck);
        if (rc || *skipped) {
            db_rollback(db);
            return rc;
        }
    }
    for (size_t k = 0; !rc && k < s->n_del; k++) {
        sqlite3_bind_int64(s->del[k], 1, j->id);
        rc = db_step_reset(db, s->del[k], "removing earlier kinematics", err);
    }
    sqlite3_stmt *st = s->ins_kin;
    if (!rc) {
        sqlite3_bind_int64(st, 1, j->id);
        sqlite3_bind_text(st, 2, j->failed ? "failed" : "ok", -1, SQLITE_STATIC);
        db_bind_text(st, 3, j->failed ? j->reason : NULL);
        if (!j->failed) {
            sqlite3_bind_text(st, 4, !j->is_pitch ? "not_pitch" : j->events_ok ? "ok" : "missing", -1, SQLITE_STATIC);
            db_bind_text(st, 5, j->is_pitch && !j->events_ok ? j->events_reason : NULL);
        }
        sqlite3_bind_int64(st, 6, (sqlite3_int64)j->n);
        db_bind_real(st, 7, j->rate);
        sqlite3_bind_int(st, 8, j->left);
        if (!j->failed) {
            int fun = !j->pose[0] && j->ghjc && j->ghjc->functional && !j->no_cluster;
            if (!j->pose[0])
                sqlite3_bind_text(st, 9, fun ? "functional" : "offset", -1, SQLITE_STATIC);
            if (fun) {
                sqlite3_bind_int64(st, 10, j->ghjc->trial_id);
                db_bind_real(st, 12, j->ghjc->rms);
                db_bind_real(st, 13, j->ghjc->rcond);
            }
            if (j->pose[0])
                sqlite3_bind_text(st, 11,
                                  p->pose_map.axes == KIN_SP_AXES_MODEL
                                      ? "segment poses (pose_axes model): the GHJC is the upper-arm pose's origin"
                                      : "segment poses (pose_axes xright_yanterior_zproximal): the GHJC is the "
                                        "upper-arm pose's origin",
                                  -1, SQLITE_STATIC);
            else if (j->no_cluster)
                sqlite3_bind_text(st, 11, "no shoulder cluster (RSAA, RSPC absent): the GHJC is the MODEL.md 2 offset "
                                  "from RSAC along -Z_T", -1, SQLITE_STATIC);
            else
                db_bind_text(st, 11, j->ghjc ? j->ghjc->note : NULL);
            sqlite3_bind_int64(st, 14, (sqlite3_int64)j->gaps.gaps_filled);
            sqlite3_bind_int64(st, 15, (sqlite3_int64)j->gaps.frames_filled);
            sqlite3_bind_int64(st, 16, (sqlite3_int64)j->gaps.gaps_left);
            sqlite3_bind_int64(st, 17, (sqlite3_int64)j->gaps.frames_left);
            sqlite3_bind_int64(st, 18, (sqlite3_int64)j->frames_invalid);
        }
        sqlite3_bind_double(st, 19, p->cutoff_hz);
        sqlite3_bind_int(st, 20, p->filter_order);
        sqlite3_bind_int64(st, 21, (sqlite3_int64)p->max_gap);
        sqlite3_bind_text(st, 22, p->deriv_method, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 23, p->registration, -1, SQLITE_STATIC);
        if (!j->failed) {
            for (int k = 0; k < 8; k++)
                db_bind_real(st, 24 + k, j->L[k]);
            if (bind_doubles(st, 32, j->q, j->n * KIN_NQ, KIN_NQ) ||
                bind_doubles(st, 33, j->qd, j->n * KIN_NQ, KIN_NQ) ||
                bind_doubles(st, 34, j->qdd, j->n * KIN_NQ, KIN_NQ) ||
                bind_doubles(st, 35, j->omega, j->n * KIN_NSEG * 3, KIN_NSEG * 3) ||
                (j->valid ? db_bind_bytes(st, 36, j->valid, j->n) : sqlite3_bind_null(st, 36)))
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding trial %lld's kinematics", j->id);
            if (j->events_ok) {
                db_bind_real(st, 37, j->peak_ir);
                db_bind_real(st, 38, j->peak_elbow_ext);
            }
        }
        sqlite3_bind_text(st, 39, j->input_hash, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 40, p->param_hash, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 41, p->version, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 42, now, -1, SQLITE_STATIC);
        if (!j->failed) {
            if (!rc && bind_doubles(st, 43, j->ghjc_path, j->n * 3, 3))
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding trial %lld's kinematics", j->id);
            for (int k = 0; k < 3; k++)
                db_bind_real(st, 44 + k, j->ghjc_trunk[k]);
        }
        if (!rc)
            rc = db_step_reset(db, st, "storing trial_kinematics", err);
        else {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
        }
    }
    for (int e = 0; !rc && !j->failed && j->events_ok && e < KIN_EVENT_N; e++) {
        const kin_event *ev = &j->ev.ev[e];
        st = s->ins_ev;
        sqlite3_bind_int64(st, 1, j->id);
        sqlite3_bind_text(st, 2, kin_event_name((kin_event_id)e), -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 3, (sqlite3_int64)ev->frame);
        sqlite3_bind_double(st, 4, (double)ev->frame / j->rate);
        sqlite3_bind_double(st, 5, j->pct[e]);
        sqlite3_bind_text(st, 6, kin_event_method_name(ev->method), -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 7, ev->estimated);
        for (int a = 0; a < KIN_NANG; a++) {
            db_bind_real(st, 8 + a, j->q[ev->frame * KIN_NQ + 3 + (size_t)a]);
            db_bind_real(st, 8 + KIN_NANG + a, j->qd[ev->frame * KIN_NQ + 3 + (size_t)a]);
        }
        rc = db_step_reset(db, st, "storing trial_event", err);
    }
    for (int e = 0; !rc && !j->failed && j->events_ok && e < KIN_FOOT_N; e++) {
        const kin_event *ev = &j->foot.ev[e];
        if (!ev->found)
            continue;
        st = s->ins_ev;
        sqlite3_bind_int64(st, 1, j->id);
        sqlite3_bind_text(st, 2, kin_foot_event_name((kin_foot_event_id)e), -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 3, (sqlite3_int64)ev->frame);
        sqlite3_bind_double(st, 4, (double)ev->frame / j->rate);
        sqlite3_bind_double(st, 5, j->foot_pct[e]);
        sqlite3_bind_text(st, 6, kin_event_method_name(ev->method), -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 7, 0);
        for (int a = 0; a < KIN_NANG; a++) {
            db_bind_real(st, 8 + a, j->q[ev->frame * KIN_NQ + 3 + (size_t)a]);
            db_bind_real(st, 8 + KIN_NANG + a, j->qd[ev->frame * KIN_NQ + 3 + (size_t)a]);
        }
        rc = db_step_reset(db, st, "storing trial_event", err);
    }
    if (!rc && !j->failed && j->events_ok && j->has_lower) {
        st = s->ins_lb;
        sqlite3_bind_int64(st, 1, j->id);
        sqlite3_bind_text(st, 2, j->lb.fp_is_fp100 ? "FP100" : "FC", -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 3, (sqlite3_int64)j->lb.fp_frame);
        db_bind_real(st, 4, j->height_m);
        db_bind_real(st, 5, j->mass_kg);
        db_bind_real(st, 6, j->lb.stride);
        db_bind_real(st, 7, j->lb.stride_angle);
        for (int k = 0; k < 3; k++)
            db_bind_real(st, 8 + k, j->lb.pelvis[k]);
        db_bind_real(st, 11, j->lb.sep_fp);
        db_bind_real(st, 12, j->lb.sep_max);
        for (int f = 0; f < 2; f++) {
            int c = 13 + 6 * f;
            if (!j->lb.has_peak[f])
                continue;
            const kin_lower_peaks *pk = &j->lb.peak[f];
            sqlite3_bind_int64(st, c, j->grf_plate[f]);
            db_bind_real(st, c + 1, pk->x_max);
            db_bind_real(st, c + 2, pk->y_max);
            db_bind_real(st, c + 3, pk->z_max);
            db_bind_real(st, c + 4, pk->mag_max);
            db_bind_real(st, c + 5, pk->rfd_max);
        }
        sqlite3_bind_double(st, 25, p->grf_cutoff_hz);
        for (int f = 0; f < 2; f++)
            if (j->lb.has_peak[f])
                db_bind_real(st, 26 + f, j->lb.peak[f].angle_at_mag);
        db_bind_real(st, 28, j->lb.pelvis_vel_max);
        db_bind_real(st, 29, j->lb.pelvis_to_torso_s);
        const kin_com_result *cr = &j->lb.com;
        const double com_v[] = {cr->knee_flexion_fp, cr->knee_flexion_br, cr->knee_ext_vel_fp, cr->knee_ext_vel_br,
                                cr->knee_ext_vel_max, cr->knee_ext_fp_br, cr->cog_vel_max, cr->cog_vel_pkh,
                                cr->torso_rotation_min, cr->hip[0][0][0], cr->hip[0][0][1], cr->hip[0][0][2],
                                cr->hip[0][1][0], cr->hip[0][1][1], cr->hip[0][1][2], cr->hip[1][0][0],
                                cr->hip[1][0][1], cr->hip[1][0][2], cr->hip[1][1][0], cr->hip[1][1][1],
                                cr->hip[1][1][2]};
        for (int k = 0; k < (int)(sizeof com_v / sizeof com_v[0]); k++)
            db_bind_real(st, 30 + k, com_v[k]);
        rc = db_step_reset(db, st, "storing trial_lower_body", err);
    }
    if (!rc && !j->failed && j->events_ok) {
        st = s->ins_cyc;
        rc = db_cycle_points(db, p->cycle_points, err);
        if (!rc) {
            sqlite3_bind_int64(st, 1, j->id);
            sqlite3_bind_int64(st, 2, (sqlite3_int64)p->cycle_points);
            if (db_bind_series(st, 3, j->cycle, p->cycle_points * 2 * KIN_NANG, 2 * KIN_NANG)) {
                sqlite3_clear_bindings(st);
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding trial %lld's cycle", j->id);
            } else {
                rc = db_step_reset(db, st, "storing cycle", err);
            }
        }
    }
    if (!rc)
        rc = db_commit(db, err);
    if (rc)
        db_rollback(db);
    return rc;
}

/* ---- the batch: reader, workers, writer -------------------------------------------------- */

typedef struct pool {
    kin_job **slots;           /* slot i % window: job i, handed in by the reader */
    unsigned char *done;       /* per slot: computed */
    size_t window;
    size_t next_claim, loaded; /* jobs claimed by workers / handed in */
    int stop;
    pthread_mutex_t mu;
    pthread_cond_t work, finished;
} pool;

static void *worker_main(void *arg)
{
    pool *pl = arg;
    kin_ws ws = {0};
    for (;;) {
        pthread_mutex_lock(&pl->mu);
        while (!pl->stop && pl->next_claim >= pl->loaded)
            pthread_cond_wait(&pl->work, &pl->mu);
        if (pl->next_claim >= pl->loaded) {
            pthread_mutex_unlock(&pl->mu);
            break;
        }
        size_t i = pl->next_claim++;
        kin_job *j = pl->slots[i % pl->window];
        pthread_mutex_unlock(&pl->mu);
        if (!j->failed)
            compute_job(j, &ws);
        pthread_mutex_lock(&pl->mu);
        pl->done[i % pl->window] = 1;
        pthread_cond_broadcast(&pl->finished);
        pthread_mutex_unlock(&pl->mu);
    }
    kin_ws_free(&ws);
    return NULL;
}

static int ncores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > KIN_MAX_JOBS ? KIN_MAX_JOBS : (int)n;
}

/* The input hash of a trial: everything its kinematics depend on. */
static void input_hash(const trial_row *t, const ghjc_session *g, const char *map_text, const kin_params *p,
                       char out[33])
{
    sbuf b;
    sbuf_init(&b);
    sbuf_addf(&b, "%s|%s|%s|%s|%s|%s|%s|%s|%.17g|%.17g", t->content_hash, t->kind, t->throws, t->dir, g->inputs_hash,
              map_text, p->param_hash, p->version, t->mass_kg, t->height_m);
    hash128_hex(sbuf_str(&b), b.len, out);
    sbuf_free(&b);
}

static void report_job(const compute_kin_options *o, const kin_job *j)
{
    if (!o->msg)
        return;
    if (j->failed)
        fprintf(o->msg, "trial %lld (%s): %s\n", j->id, j->path, j->reason);
    else if (j->is_pitch && !j->events_ok)
        fprintf(o->msg, "trial %lld (%s): kinematics stored; no pitch cycle: %s\n", j->id, j->path, j->events_reason);
}

static void copy_col(sqlite3_stmt *st, int c, char *buf, size_t n)
{
    const char *v = (const char *)sqlite3_column_text(st, c);
    snprintf(buf, n, "%s", v ? v : "");
}

/* Reads the next trial row of kin_trials.sql into *t (t->path owned by the caller). */
static int read_row(sqlite3_stmt *tq, trial_row *t)
{
    memset(t, 0, sizeof *t);
    t->id = sqlite3_column_int64(tq, 0);
    const char *path = (const char *)sqlite3_column_text(tq, 1);
    if (!(t->path = strdup(path ? path : "")))
        return PL_ENOMEM;
    copy_col(tq, 2, t->content_hash, sizeof t->content_hash);
    t->frames = sqlite3_column_int64(tq, 3);
    t->rate = sqlite3_column_double(tq, 4);
    t->analog_rate = sqlite3_column_double(tq, 5);
    copy_col(tq, 6, t->kind, sizeof t->kind);
    t->session_id = sqlite3_column_int64(tq, 7);
    copy_col(tq, 8, t->throws, sizeof t->throws);
    copy_col(tq, 9, t->dir, sizeof t->dir);
    t->map_id = sqlite3_column_int64(tq, 10);
    copy_col(tq, 11, t->stored_hash, sizeof t->stored_hash);
    t->mass_kg = sqlite3_column_type(tq, 12) == SQLITE_NULL ? NAN : sqlite3_column_double(tq, 12);
    t->height_m = sqlite3_column_type(tq, 13) == SQLITE_NULL ? NAN : sqlite3_column_double(tq, 13);
    return PL_OK;
}

typedef struct batch {
    sqlite3 *db;
    const compute_kin_options *o;
    compute_kin_stats *st;
    kin_params p;
    stmts s;
    sqlite3_stmt *tq;
    sqlite3_stmt *stored_q;    /* kin_stored.sql */
    int stored_ok;             /* the last trial stored_hash_now read has status 'ok' */
    int file_checked;          /* db_quick_check ran (once per run, see store_next) */
    trial_row *rows;           /* the work list, read whole before any write (see compute_kin) */
    size_t n_rows, next_row;
    pool pl;
    ghjc_session **sessions;   /* each allocated alone, so jobs may point at them */
    size_t n_sessions;
    names_map *map;
    long long map_id;
    sbuf map_text;
    progress bar;
    size_t handed, stored, considered;
} batch;

/* The input hash stored for trial id now (another pitchlab may have stored it since the work
 * list was read), "" when it has none. */
static int stored_hash_now(batch *b, long long id, char *buf, size_t n, pl_err *err)
{
    sqlite3_bind_int64(b->stored_q, 1, id);
    int r = sqlite3_step(b->stored_q);
    const char *h = r == SQLITE_ROW ? (const char *)sqlite3_column_text(b->stored_q, 0) : NULL;
    const char *status = r == SQLITE_ROW ? (const char *)sqlite3_column_text(b->stored_q, 1) : NULL;
    b->stored_ok = status && !strcmp(status, "ok");
    snprintf(buf, n, "%s", h ? h : "");
    int rc = r == SQLITE_ROW || r == SQLITE_DONE ? PL_OK : db_fail(b->db, "reading stored kinematics", err);
    sqlite3_reset(b->stored_q);
    return rc;
}

/* Reads trials until one job is handed to the workers (*handed_one = 1) or the trials end
 * (*more = 0).  Unchanged trials are counted and skipped here. */
static int hand_in_next(batch *b, int *more, pl_err *err)
{
    for (;;) {
        if (b->next_row == b->n_rows) {
            *more = 0;
            return PL_OK;
        }
        b->considered++;
        trial_row t = b->rows[b->next_row];
        b->rows[b->next_row++].path = NULL; /* the path now belongs to t */
        int rc = b->o->force ? PL_OK : stored_hash_now(b, t.id, t.stored_hash, sizeof t.stored_hash, err);
        if (!rc && t.map_id != b->map_id) {
            names_map_free(b->map);
            b->map = NULL;
            sbuf_reset(&b->map_text);
            b->map_id = t.map_id;
            rc = load_map(&b->s, t.map_id, &b->map, &b->map_text, err);
        }
        ghjc_session *g = NULL;
        for (size_t k = 0; !rc && k < b->n_sessions; k++)
            if (b->sessions[k]->session_id == t.session_id)
                g = b->sessions[k];
        if (!rc && !g) {
            ghjc_session **ns = realloc(b->sessions, (b->n_sessions + 1) * sizeof *ns);
            g = malloc(sizeof *g);
            if (ns)
                b->sessions = ns;
            if (!ns || !g) {
                free(g);
                g = NULL;
                rc = pl_fail(err, PL_ENOMEM, "out of memory");
            } else {
                b->sessions[b->n_sessions++] = g;
                rc = fit_session(&b->s, t.session_id, &t, &b->p, b->map, g, err);
            }
        }
        if (rc) {
            free(t.path);
            return rc;
        }
        char ih[33];
        input_hash(&t, g, sbuf_str(&b->map_text), &b->p, ih);
        if (!b->o->force && !strcmp(t.stored_hash, ih)) {
            b->st->unchanged++;
            free(t.path);
            progress_update(&b->bar, b->considered, 0);
            continue;
        }
        kin_job *j = NULL;
        rc = load_job(&b->s, &t, &b->p, b->map, g, ih, &j, err);
        if (rc) {
            job_free(j);
            free(t.path);
            return rc;
        }
        j->path = t.path;
        size_t slot = b->handed % b->pl.window;
        pthread_mutex_lock(&b->pl.mu);
        b->pl.slots[slot] = j;
        b->pl.done[slot] = 0;
        b->pl.loaded = ++b->handed;
        pthread_cond_broadcast(&b->pl.work);
        pthread_mutex_unlock(&b->pl.mu);
        return PL_OK;
    }
}

/* Waits for the oldest handed-in job and stores it. */
static int store_next(batch *b, pl_err *err)
{
    size_t slot = b->stored % b->pl.window;
    pthread_mutex_lock(&b->pl.mu);
    while (!b->pl.done[slot])
        pthread_cond_wait(&b->pl.finished, &b->pl.mu);
    kin_job *j = b->pl.slots[slot];
    b->pl.slots[slot] = NULL;
    pthread_mutex_unlock(&b->pl.mu);
    pl_err werr;
    pl_clear(&werr);
    int skipped = 0;
    int rc = PL_OK;
    if (j->failed && !b->file_checked) {
        /* A failure about to replace a good result may come from a damaged page read as
         * missing input: the file is checked once before anything good is replaced. */
        char h[40];
        rc = stored_hash_now(b, j->id, h, sizeof h, &werr);
        if (!rc && b->stored_ok) {
            b->file_checked = 1;
            rc = db_quick_check(b->db, &werr);
        }
    }
    if (!rc)
        rc = store_job(b->db, &b->s, j, &b->p, b->o->force ? NULL : b->stored_q, &skipped, &werr);
    if (!rc && skipped) {
        /* Stored meanwhile by another pitchlab with the same inputs: done once is enough. */
        b->st->unchanged++;
        job_free(j);
        b->stored++;
        progress_update(&b->bar, b->considered, 0);
        return PL_OK;
    }
    if (rc) {
        if (werr.msg[0])
            rc = pl_fail(err, rc, "trial %lld: %s", j->id, werr.msg);
    } else {
        report_job(b->o, j);
        if (j->failed) {
            b->st->failed++;
        } else {
            b->st->computed++;
            b->st->frames += j->n;
            if (j->is_pitch && !j->events_ok)
                b->st->no_events++;
        }
    }
    job_free(j);
    b->stored++;
    progress_update(&b->bar, b->considered, 0);
    return rc;
}

int compute_kin(sqlite3 *db, const compute_kin_options *o, compute_kin_stats *st, pl_err *err)
{
    memset(st, 0, sizeof *st);
    batch *b = calloc(1, sizeof *b);
    if (!b)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    b->db = db;
    b->o = o;
    b->st = st;
    b->map_id = -1;
    sbuf_init(&b->map_text);
    int rc = load_params(db, &b->p, err);
    if (!rc)
        rc = load_pose_params(db, &b->p, err);
    if (!rc)
        rc = stmts_open(db, &b->s, err);
    if (!rc)
        rc = prep(db, "sql/queries/kin_trials.sql", &b->tq, err);
    if (!rc && o->trial_id > 0)
        sqlite3_bind_int64(b->tq, 1, o->trial_id);
    if (!rc) {
        sqlite3_bind_int64(b->tq, 2, o->shard.n);
        sqlite3_bind_int64(b->tq, 3, o->shard.k);
    }
    if (!rc)
        rc = prep(db, "sql/queries/kin_stored.sql", &b->stored_q, err);
    /* The work list is read whole and the statement reset before the first trial is stored:
     * a statement still reading would hold its snapshot across BEGIN IMMEDIATE, and once
     * another pitchlab committed, SQLite could only answer SQLITE_BUSY_SNAPSHOT, which no
     * busy timeout waits out. */
    size_t cap = 0;
    int step = SQLITE_DONE;
    while (!rc && (step = sqlite3_step(b->tq)) == SQLITE_ROW) {
        if (b->n_rows == cap) {
            cap = cap ? 2 * cap : 256;
            trial_row *nr = realloc(b->rows, cap * sizeof *nr);
            if (!nr) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the list of trials");
                break;
            }
            b->rows = nr;
        }
        if (read_row(b->tq, &b->rows[b->n_rows]))
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the list of trials");
        else
            b->n_rows++;
    }
    if (!rc && step != SQLITE_DONE)
        rc = db_fail(db, "reading trials", err);
    if (b->tq)
        sqlite3_reset(b->tq);
    size_t total = b->n_rows;
    if (!rc && o->trial_id > 0 && total == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "no trial %lld", o->trial_id);
    st->trials = total;

    int jobs = o->jobs > 0 ? (o->jobs > KIN_MAX_JOBS ? KIN_MAX_JOBS : o->jobs) : ncores();
    pool *pl = &b->pl;
    pl->window = (size_t)jobs * KIN_WINDOW_PER_JOB;
    pl->slots = calloc(pl->window, sizeof *pl->slots);
    pl->done = calloc(pl->window, 1);
    if (!rc && (!pl->slots || !pl->done))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    pthread_mutex_init(&pl->mu, NULL);
    pthread_cond_init(&pl->work, NULL);
    pthread_cond_init(&pl->finished, NULL);
    pthread_t tid[KIN_MAX_JOBS];
    int started = 0;
    for (; !rc && started < jobs; started++)
        if (pthread_create(&tid[started], NULL, worker_main, pl) != 0)
            break;
    if (!rc && started == 0)
        rc = pl_fail(err, PL_ENOMEM, "cannot start a compute thread");

    /* As the importer does: checkpoint the WAL every KIN_CHECKPOINT_PAGES rather than every
     * 1,000 pages, since each checkpoint syncs and a trial writes some 30 pages. */
    sqlite3_wal_autocheckpoint(db, KIN_CHECKPOINT_PAGES);
    progress_start(&b->bar, o->progress ? o->msg : NULL, "compute", total);
    int more = 1;
    while (!rc && (more || b->stored < b->handed)) {
        if (more && b->handed - b->stored < pl->window)
            rc = hand_in_next(b, &more, err);
        else
            rc = store_next(b, err);
    }
    progress_end(&b->bar);
    sqlite3_wal_autocheckpoint(db, 1000);

    pthread_mutex_lock(&pl->mu);
    pl->stop = 1;
    pthread_cond_broadcast(&pl->work);
    pthread_mutex_unlock(&pl->mu);
    for (int k = 0; k < started; k++)
        pthread_join(tid[k], NULL);
    for (size_t k = 0; pl->slots && k < pl->window; k++)
        job_free(pl->slots[k]);
    pthread_mutex_destroy(&pl->mu);
    pthread_cond_destroy(&pl->work);
    pthread_cond_destroy(&pl->finished);
    free(pl->slots);
    free(pl->done);
    for (size_t k = 0; k < b->n_sessions; k++)
        free(b->sessions[k]);
    free(b->sessions);
    names_map_free(b->map);
    sbuf_free(&b->map_text);
    stmts_close(&b->s);
    sqlite3_finalize(b->tq);
    sqlite3_finalize(b->stored_q);
    for (size_t k = b->next_row; k < b->n_rows; k++)
        free(b->rows[k].path);
    free(b->rows);
    free(b);
    if (!rc && st->failed)
        rc = pl_fail(err, PL_EPARTIAL, "%zu of %zu trials could not be computed (reasons above; also in "
                                       "trial_kinematics.reason)", st->failed, st->trials);
    return rc;
}

/* ---- export ----------------------------------------------------------------------------- */

static void put_value(FILE *out, double v, double scale)
{
    fputc(',', out);
    if (isfinite(v))
        fprintf(out, "%.9g", v * scale);
}

int compute_kin_export_csv(sqlite3 *db, long long trial_id, FILE *out, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = prep(db, "sql/queries/kin_export.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial_id);
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOTFOUND, "trial %lld has no kinematics (run: pitchlab compute)", trial_id);
    }
    if (strcmp((const char *)sqlite3_column_text(st, 0), "ok") != 0) {
        rc = pl_fail(err, PL_EDATA, "trial %lld: kinematics could not be computed: %s", trial_id,
                     (const char *)sqlite3_column_text(st, 1));
        sqlite3_finalize(st);
        return rc;
    }
    size_t n = (size_t)sqlite3_column_int64(st, 2);
    double rate = sqlite3_column_double(st, 3);
    double *q = malloc((n ? n : 1) * KIN_NQ * sizeof *q), *qd = malloc((n ? n : 1) * KIN_NQ * sizeof *qd);
    int brc = !q || !qd ? BLOB_E_NOMEM : db_column_series(st, 4, n * KIN_NQ, q);
    if (!brc)
        brc = db_column_series(st, 5, n * KIN_NQ, qd);
    if (brc) {
        sqlite3_finalize(st);
        free(q);
        free(qd);
        return brc == BLOB_E_NOMEM ? pl_fail(err, PL_ENOMEM, "out of memory reading trial %lld's kinematics", trial_id)
                                   : pl_fail(err, PL_EMALFORMED, "trial %lld: stored kinematics: %s", trial_id,
                                             blob_strerror(brc));
    }
    const double deg = 180.0 / 3.14159265358979323846;
    fputs("frame,time_s,trunk_x_m,trunk_y_m,trunk_z_m", out);
    for (int a = 0; a < KIN_NANG; a++)
        fprintf(out, ",%s_deg,%s_vel_dps", angle_names[a], angle_names[a]);
    fputc('\n', out);
    for (size_t i = 0; i < n; i++) {
        fprintf(out, "%zu,%.9g", i, (double)i / rate);
        for (int c = 0; c < 3; c++)
            put_value(out, q[i * KIN_NQ + (size_t)c], 1.0);
        for (int a = 0; a < KIN_NANG; a++) {
            put_value(out, q[i * KIN_NQ + 3 + (size_t)a], deg);
            put_value(out, qd[i * KIN_NQ + 3 + (size_t)a], deg);
        }
        fputc('\n', out);
    }
    sqlite3_finalize(st);
    free(q);
    free(qd);
    if (ferror(out))
        return pl_fail(err, PL_EIO, "writing the CSV failed");
    return PL_OK;
}
