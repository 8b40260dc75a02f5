/* compute_kin.c - the kinematics stage (compute_kin.h; MODEL.md 1-3, 6, 7).
 *
 * The calling thread reads each trial's rows into a kin_trial_job (markers decoded to doubles,
 * or a markerless trial's poses picked by kin_trial_poses; C3D events; the force plates'
 * channels, from which kin_plates_feet gives the lead-foot plate's vertical force and the
 * ground reaction force under each foot), hands it to the worker threads, and stores the finished jobs in trial order, one
 * transaction each.  Workers run the leaf kin_trial_compute (src/kin/trial.h) with
 * workspaces of their own; only the calling thread touches SQLite.  The functional GHJC of a
 * session is fitted (kin_trial_ghjc_fit) by the calling thread when it meets the session's
 * first trial, before any of the session's trials is handed out, so every worker sees the
 * finished fit.  Every read tells the end of the rows from an error, which stops the stage. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compute/compute_kin.h"
#include "base/blob.h"
#include "base/db.h"
#include "base/db_ckpt.h"
#include "base/hash.h"
#include "base/jsonnum.h"
#include "kin/deriv.h"
#include "kin/events.h"
#include "kin/filter.h"
#include "kin/lower.h"
#include "kin/plates.h"
#include "kin/segpose.h"
#include "kin/trial.h"
#include "names.h"
#include "base/pool.h"
#include "base/progress.h"
#include "base/stage.h"
#include "base/sbuf.h"
#include "base/version.h"

#define KIN_NQ KIN_TRIAL_NQ     /* skeletal coordinates (MODEL.md 3) */
#define KIN_NANG KIN_TRIAL_NANG /* angles among them: coordinates 3..12 */
#define KIN_NSEG KIN_TRIAL_NSEG /* trunk, humerus, forearm, hand */
#define KIN_MAX_JOBS 64
#define KIN_WINDOW_PER_JOB 4
#define KIN_MAX_FRAMES 1000000u  /* over an hour at 250 Hz: a longer trial is refused, not allocated (~2 KiB a frame) */
#define KIN_MAX_PLATES 64        /* force plates of a trial considered (C3D files carry a few) */
#define KIN_MAX_CAL 256          /* entries of a stored calibration matrix (16 x 16, the C3D reader's cap) */

static const char *const angle_names[KIN_NANG] = {
    "trunk_tilt",   "trunk_lean",    "trunk_rotation",        "gh_abduction",   "gh_horizontal_abduction",
    "gh_rotation",  "elbow_flexion", "wrist_flexion",         "wrist_ulnar_deviation", "wrist_pronation"};


/* ---- parameters ------------------------------------------------------------------------ */

typedef struct kin_params {
    kin_trial_params t;        /* what the leaf uses */
    char deriv_method[16];
    char registration[16];
    char param_hash[33];
    const char *version;
    kin_segpose_map pose_map;  /* pose_labels, pose_axes: which pose is which segment */
} kin_params;

static int load_params(const stage_params *pp, kin_params *p, pl_err *err)
{
    double v[16];
    static const char *const names[] = {"max_gap",          "filter_cutoff_hz",     "filter_order",
                                        "deriv_spline_cutoff_hz", "ghjc_offset_factor", "fc_force_threshold_n",
                                        "fc_foot_speed_mps", "mer_window_s",        "br_median_frames",
                                        "br_distance_m",    "br_wrist_lag_s",       "mir_window_s",
                                        "event_max_iterations", "cycle_points",     "marker_jump_max_m",
                                        "ghjc_min_rcond"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        int rc = stage_param(pp, names[i], &v[i], err);
        if (rc)
            return rc;
    }
    double lm_mer, lm_br, min_frames;
    int rc = stage_param(pp, "cycle_landmark_mer_pct", &lm_mer, err);
    if (!rc)
        rc = stage_param(pp, "cycle_landmark_br_pct", &lm_br, err);
    if (!rc)
        rc = stage_param(pp, "ghjc_min_frames", &min_frames, err);
    if (rc)
        return rc;
    if (v[0] < 0 || v[0] != floor(v[0]))
        return pl_fail(err, PL_EDATA, "max_gap must be a whole number of frames >= 0, not %g", v[0]);
    p->t.max_gap = (size_t)v[0];
    p->t.cutoff_hz = v[1];
    if (v[2] < 2 || v[2] > 2 * KIN_FILTER_MAX_ORDER || fmod(v[2], 2.0) != 0)
        return pl_fail(err, PL_EDATA, "filter_order must be even (a zero-lag filter runs each pass at half the order), "
                                      "2..%d, not %g", 2 * KIN_FILTER_MAX_ORDER, v[2]);
    p->t.filter_order = (int)v[2];
    p->t.spline_cutoff_hz = v[3];
    p->t.ghjc_offset_factor = v[4];
    p->t.ev.fc_force_threshold_n = v[5];
    p->t.ev.fc_foot_speed_threshold_mps = v[6];
    p->t.ev.mer_window_s = v[7];
    if (v[8] < 1 || v[8] > KIN_EVENTS_MAX_BASELINE || v[8] != floor(v[8]))
        return pl_fail(err, PL_EDATA, "br_median_frames must be a whole number 1..%d, not %g", KIN_EVENTS_MAX_BASELINE, v[8]);
    p->t.ev.br_baseline_frames = (size_t)v[8];
    p->t.ev.br_distance_threshold_m = v[9];
    p->t.ev.br_wrist_lag_s = v[10];
    p->t.ev.mir_window_s = v[11];
    if (v[12] < 1 || v[12] != floor(v[12]) || v[12] > 1000)
        return pl_fail(err, PL_EDATA, "event_max_iterations must be a whole number 1..1000, not %g", v[12]);
    p->t.ev.max_iterations = (size_t)v[12];
    if (v[13] < 2 || v[13] != floor(v[13]) || v[13] > 100001)
        return pl_fail(err, PL_EDATA, "cycle_points must be a whole number 2..100001, not %g", v[13]);
    p->t.cycle_points = (size_t)v[13];
    if (!(v[14] > 0))
        return pl_fail(err, PL_EDATA, "marker_jump_max_m must be positive, not %g", v[14]);
    p->t.jump_max_m = v[14];
    p->t.ghjc_opts = KIN_GHJC_OPTS_DEFAULT;
    p->t.ghjc_opts.min_rcond = v[15];
    if (min_frames < 1 || min_frames != floor(min_frames))
        return pl_fail(err, PL_EDATA, "ghjc_min_frames must be a whole number >= 1, not %g", min_frames);
    p->t.ghjc_opts.min_frames = (size_t)min_frames;
    for (size_t i = 0; i < kin_com_param_count(); i++)
        if ((rc = stage_param(pp, kin_com_param_name(i), kin_com_param_slot(&p->t.com, i), err)))
            return rc;
    if ((rc = stage_param(pp, "gravity", &p->t.gravity, err)) ||
        (rc = stage_param(pp, "grf_filter_cutoff_hz", &p->t.grf_cutoff_hz, err)))
        return rc;
    if (!(p->t.grf_cutoff_hz > 0))
        return pl_fail(err, PL_EDATA, "grf_filter_cutoff_hz must be positive, not %g", p->t.grf_cutoff_hz);
    p->t.landmark_mer_pct = lm_mer;
    p->t.landmark_br_pct = lm_br;
    if ((rc = stage_param_text(pp, "deriv_method", p->deriv_method, sizeof p->deriv_method, err)))
        return rc;
    if (strcmp(p->deriv_method, "central") && strcmp(p->deriv_method, "spline"))
        return pl_fail(err, PL_EDATA, "deriv_method must be central or spline, not \"%s\"", p->deriv_method);
    p->t.spline = !strcmp(p->deriv_method, "spline");
    if ((rc = stage_param_text(pp, "cycle_registration", p->registration, sizeof p->registration, err)))
        return rc;
    if (strcmp(p->registration, "linear") && strcmp(p->registration, "landmark"))
        return pl_fail(err, PL_EDATA, "cycle_registration must be linear or landmark, not \"%s\"", p->registration);
    p->t.landmark = !strcmp(p->registration, "landmark");
    if (p->t.landmark && !(0 < lm_mer && lm_mer < lm_br && lm_br < 100))
        return pl_fail(err, PL_EDATA, "cycle landmarks need 0 < cycle_landmark_mer_pct < cycle_landmark_br_pct < 100");
    /* Settings the leaves would refuse for every trial are refused once, here. */
    kin_filter *f = NULL;
    int frc = kin_filter_alloc(&f, (size_t)p->t.filter_order / 2, p->t.cutoff_hz, 4.0 * (p->t.cutoff_hz + 1.0),
                             KIN_FILTER_CUTOFF_ZERO_LAG);
    kin_filter_free(f);
    if (frc)
        return pl_fail(err, PL_EDATA, "filter_cutoff_hz %g: %s", p->t.cutoff_hz, kin_filter_strerror(frc));
    if (p->t.spline) {
        double lam;
        if (kin_deriv_spline_lambda(p->t.spline_cutoff_hz, 4.0 * (p->t.spline_cutoff_hz + 1.0), &lam))
            return pl_fail(err, PL_EDATA, "deriv_spline_cutoff_hz must be positive, not %g", p->t.spline_cutoff_hz);
    }
    snprintf(p->param_hash, sizeof p->param_hash, "%s", stage_param_hash(pp));
    p->version = pitchlab_version();
    return PL_OK;
}



/* The model markers, by kin/trial.h's index. */
#define M_COUNT KIN_TRIAL_TM_COUNT

/* ---- one trial's inputs and results ------------------------------------------------------ */

typedef struct ghjc_session {
    long long session_id;      /* 0: no session (no functional fit possible) */
    kin_trial_ghjc fit;        /* the centre in the cluster frame */
    long long trial_id;
    double rms, rcond;
    char note[300];
    char inputs_hash[33];      /* hash of the candidate trials' content hashes */
} ghjc_session;

/* The result's series the worker encodes (blob.h) for the writer. */
enum { KE_Q, KE_QD, KE_QDD, KE_OMEGA, KE_VALID, KE_GHJC, KE_CYCLE, KE_N };

/* A trial as read (the kin_trial_input's arrays, owned) and as computed (r). */
typedef struct kin_trial_job {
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
    double *fz;                /* lead-foot plate vertical force, n_analog samples, or NULL */
    size_t n_analog, analog_per_frame;
    double mass_kg, height_m;  /* the pitcher's, NaN when not measured */
    double *grf[2];            /* lab GRF of the lead [0] and rear [1] plates, n_grf x 3, or NULL */
    long long grf_plate[2];    /* their FORCE_PLATFORM indices */
    size_t n_grf;
    double analog_rate;
    /* A markerless trial: the four points (segpose.h) of the throwing side's trunk, upper-arm,
     * forearm and hand poses, n x 12 each, and the pelvis origin (n x 3); all NULL otherwise. */
    double *pose[KIN_NSEG];
    double *pelvis;
    const ghjc_session *ghjc;  /* the session's fit (owned by the reader) */
    const kin_params *p;
    int failed;                /* the trial's rows cannot be computed: reason says why */
    char reason[512];
    kin_trial_result r;        /* filled by the worker */
    unsigned char *enc[KE_N];  /* r's series as stored BLOBs, encoded by the worker (NULL: not) */
    size_t enc_len[KE_N];
    /* Markers read but not yet decoded (decode_markers), in the order of their rows: the
     * reader copies the stored bytes, a worker decodes them into mk. */
    size_t n_raw;
    int raw_m[M_COUNT];        /* the model marker of each */
    char *raw_label[M_COUNT];  /* its label (owned) */
    unsigned char *raw[M_COUNT]; /* the BLOB's bytes (owned) */
    size_t raw_len[M_COUNT];
    int need_poses;            /* a marker did not decode on the worker: the writer tries the poses */
    int oom;                   /* memory ran out decoding them: the writer stops the stage */
} kin_trial_job;

/* Frees the markers not decoded. */
static void raw_free(kin_trial_job *j)
{
    for (size_t k = 0; k < j->n_raw; k++) {
        free(j->raw[k]);
        free(j->raw_label[k]);
    }
    j->n_raw = 0;
}

static void job_free(kin_trial_job *j)
{
    if (!j)
        return;
    for (int m = 0; m < M_COUNT; m++)
        free(j->mk[m]);
    free(j->path);
    free(j->fz);
    free(j->grf[0]);
    free(j->grf[1]);
    for (int s = 0; s < KIN_NSEG; s++)
        free(j->pose[s]);
    free(j->pelvis);
    kin_trial_result_free(&j->r);
    for (int k = 0; k < KE_N; k++)
        free(j->enc[k]);
    raw_free(j);
    free(j);
}

/* Marks the trial failed with a one-line reason; returns -1 (the "trial's own data" result). */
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

/* The leaf's view of job j. */
static void job_input(const kin_trial_job *j, kin_trial_input *in)
{
    memset(in, 0, sizeof *in);
    in->n = j->n;
    in->rate = j->rate;
    in->is_pitch = j->is_pitch;
    in->left = j->left;
    memcpy(in->throw_dir, j->throw_dir, sizeof in->throw_dir);
    for (int m = 0; m < M_COUNT; m++)
        in->mk[m] = j->mk[m];
    for (int s = 0; s < KIN_NSEG; s++)
        in->pose[s] = j->pose[s];
    in->pelvis = j->pelvis;
    in->ghjc = j->ghjc ? &j->ghjc->fit : NULL;
    in->has_fc_event = j->has_fc_event;
    in->has_release = j->has_release;
    in->fc_event_frame = j->fc_event_frame;
    in->release_frame = j->release_frame;
    in->fz = j->fz;
    in->n_analog = j->fz ? j->n_analog : 0;
    in->analog_per_frame = j->analog_per_frame;
    in->grf[0] = j->grf[0];
    in->grf[1] = j->grf[1];
    in->n_grf = j->n_grf;
    in->analog_rate = j->analog_rate;
    in->mass_kg = j->mass_kg;
    in->height_m = j->height_m;
}

/* Decodes the markers read as bytes into j->mk, in the order of their rows: metres, NaN where
 * a sample is missing.  Returns 0; -1 with j->reason for the first that does not decode
 * (decoded before it stay; its own array is all NaN; none after it is decoded); a pl_code when
 * memory runs out.  Frees the bytes either way. */
static int decode_markers(kin_trial_job *j, blob_ctx *cx)
{
    int rc = 0;
    float *b = j->n_raw ? malloc((j->n ? j->n : 1) * 4 * sizeof *b) : NULL;
    if (j->n_raw && !b)
        rc = PL_ENOMEM;
    for (size_t r = 0; r < j->n_raw && !rc; r++) {
        int m = j->raw_m[r];
        if (!(j->mk[m] = malloc(j->n * 3 * sizeof(double)))) {
            rc = PL_ENOMEM;
            break;
        }
        int brc = blob_decode_f32_cx(cx, j->raw[r], j->raw_len[r], j->n * 4, b);
        if (brc) {
            for (size_t i = 0; i < 3 * j->n; i++)
                j->mk[m][i] = NAN;
            rc = job_fail(j, "marker %s: %s", j->raw_label[r], blob_strerror(brc));
            break;
        }
        for (size_t i = 0; i < j->n; i++) {
            int missing = b[4 * i + 3] < 0;
            for (int k = 0; k < 3; k++)
                j->mk[m][3 * i + (size_t)k] = missing ? NAN : b[4 * i + (size_t)k];
        }
    }
    free(b);
    raw_free(j);
    return rc;
}

/* The worker's part: the leaf, or the reader's failure carried into the result. */
static void compute_job(kin_trial_job *j, kin_trial_ws *ws, blob_ctx *cx)
{
    if (!j->failed && j->n_raw) {
        int drc = decode_markers(j, cx);
        if (drc < 0) {
            j->need_poses = 1; /* the writer reads the poses, as the reader would have */
            return;
        }
        if (drc > 0) {
            j->oom = 1; /* the writer stops the stage, as the reader would have */
            return;
        }
    }
    if (j->failed) {
        memset(&j->r, 0, sizeof j->r);
        j->r.failed = 1;
        memcpy(j->r.reason, j->reason, sizeof j->r.reason);
        return;
    }
    kin_trial_input in;
    job_input(j, &in);
    /* The decoded markers are the leaf's work copies (nothing reads them after it). */
    (void)kin_trial_compute_take(&j->p->t, &in, j->mk, ws, &j->r);
    if (j->r.failed)
        return;
    /* The BLOBs are encoded here, in parallel, not by the one writer; a series whose encoding
     * runs out of memory stays NULL and the writer encodes it (or reports it). */
    const double *v[KE_N] = {j->r.q, j->r.qd, j->r.qdd, j->r.omega, NULL, j->r.ghjc_path,
                             j->r.events_ok ? j->r.cycle : NULL};
    const size_t cols[KE_N] = {KIN_NQ, KIN_NQ, KIN_NQ, KIN_NSEG * 3, 1, 3, 2 * KIN_NANG};
    const size_t rows[KE_N] = {j->n, j->n, j->n, j->n, j->n, j->n, j->p->t.cycle_points};
    for (int k = 0; k < KE_N; k++)
        if (v[k] && blob_encode_cx(cx, v[k], rows[k] * cols[k], cols[k], &j->enc[k], &j->enc_len[k]) != BLOB_OK)
            j->enc[k] = NULL;
    if (j->r.valid && blob_encode_u8_cx(cx, j->r.valid, j->n, &j->enc[KE_VALID], &j->enc_len[KE_VALID]) != BLOB_OK)
        j->enc[KE_VALID] = NULL;
}


/* ---- reading a trial (calling thread) ---------------------------------------------------- */

/* The stage's statements (base/stage.h), by index. */
enum {
    KQ_MARKERS, KQ_MAP, KQ_EVENTS, KQ_ANALOG, KQ_CAND, KQ_INS_KIN, KQ_INS_EV, KQ_INS_CYC,
    KQ_POSES, KQ_PLATES, KQ_INS_LB, KQ_DELETE, KQ_TRIALS, KQ_STORED, KQ_N
};
static const char *const kin_queries[KQ_N] = {
    "sql/queries/kin_markers.sql",           "sql/queries/kin_marker_map.sql",   "sql/queries/kin_c3d_events.sql",
    "sql/queries/kin_analog.sql",
    "sql/queries/kin_ghjc_candidates.sql",   "sql/queries/kin_insert_kinematics.sql",
    "sql/queries/kin_insert_event.sql",      "sql/queries/kin_insert_cycle.sql", "sql/queries/kin_poses.sql",
    "sql/queries/kin_plates.sql",            "sql/queries/kin_insert_lower_body.sql",
    "sql/queries/kin_delete.sql", /* several statements, run in order */
    "sql/queries/kin_trials.sql",            "sql/queries/kin_stored.sql",
};
#define Q(s, i) stage_sql_get((s), (i))

/* The trial row as kin_trials.sql selects it. */
typedef struct trial_row {
    long long id, session_id, map_id;
    char *path;
    char content_hash[40], kind[16], throws[4], dir[4], stored_hash[40];
    long long frames;
    double rate, analog_rate;
    double mass_kg, height_m;  /* NaN when not measured */
} trial_row;

/* The end of a read: PL_OK when sqlite3_step said SQLITE_DONE (r), else the database's error
 * (a damaged page must not read as "no more rows"). */
static int read_end(sqlite3_stmt *st, int r, const char *what, pl_err *err)
{
    return r == SQLITE_DONE ? PL_OK : db_fail(sqlite3_db_handle(st), what, err);
}

/* The session's marker map (NULL when it has none: the import-time model names apply). */
static int load_map(stage_sql *s, long long map_id, names_map **out, sbuf *text, pl_err *err)
{
    *out = NULL;
    if (!map_id)
        return PL_OK;
    if (names_map_alloc(out))
        return pl_fail(err, PL_ENOMEM, "out of memory for a marker map");
    sqlite3_bind_int64(Q(s, KQ_MAP), 1, map_id);
    int rc = PL_OK, r;
    while (!rc && (r = sqlite3_step(Q(s, KQ_MAP))) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(Q(s, KQ_MAP), 0);
        const char *model = (const char *)sqlite3_column_text(Q(s, KQ_MAP), 1);
        names_error ne;
        if (names_map_set(*out, label, model, &ne))
            rc = pl_fail(err, PL_EDATA, "marker map %lld: %s", map_id, ne.message);
        if (text)
            sbuf_addf(text, "%s=%s;", label ? label : "", model ? model : "");
    }
    if (!rc)
        rc = read_end(Q(s, KQ_MAP), r, "reading the marker map", err);
    sqlite3_reset(Q(s, KQ_MAP));
    return rc;
}

/* Reads the markers of trial `id` by model name: their stored bytes into j->raw, which a
 * worker decodes into j->mk (decode_markers), so this thread only copies them.  Returns -1
 * with j->reason for a trial that cannot be computed, 0 on success, a pl_code for database
 * trouble.  Whatever fails here is decided as if every marker before it had been decoded
 * first: a marker that does not decode, in row order, is the reason before a later row's. */
static int load_markers(stage_sql *s, blob_ctx *cx, long long id, const names_map *map, kin_trial_job *j, pl_err *err)
{
    sqlite3_stmt *st = Q(s, KQ_MARKERS);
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
            if (!strcmp(model, kin_trial_marker_name(k)))
                m = k;
        if (m < 0)
            continue;
        if (owner[m]) {
            if (!(rc = decode_markers(j, cx)))
                rc = job_fail(j, "markers %s and %s both map to %s", owner[m], label, kin_trial_marker_name(m));
            break;
        }
        snprintf(owner_buf[m], sizeof owner_buf[m], "%s", label);
        owner[m] = owner_buf[m];
        size_t count = db_column_series_count(st, 2, 4);
        if (count != j->n * 4) {
            if (!(rc = decode_markers(j, cx)))
                rc = job_fail(j, "marker %s holds samples of another length than %zu frames", label, j->n);
            break;
        }
        size_t len = (size_t)sqlite3_column_bytes(st, 2);
        const void *bytes = sqlite3_column_blob(st, 2);
        size_t k = j->n_raw;
        j->raw[k] = malloc(len ? len : 1);
        j->raw_label[k] = strdup(label ? label : "");
        if (!j->raw[k] || !j->raw_label[k]) {
            free(j->raw[k]);
            free(j->raw_label[k]);
            rc = PL_ENOMEM;
            break;
        }
        if (len)
            memcpy(j->raw[k], bytes, len);
        j->raw_len[k] = len;
        j->raw_m[k] = m;
        j->n_raw++;
    }
    if (rc == PL_ENOMEM)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for markers");
    else if (!rc)
        rc = read_end(st, r, "reading markers", err);
    sqlite3_reset(st);
    if (rc)
        return rc;
    /* The required markers are there when their rows are, decoded or not. */
    const double *present[M_COUNT] = {0};
    for (size_t k = 0; k < j->n_raw; k++)
        present[j->raw_m[k]] = (const double *)j->raw[k];
    char why[sizeof j->reason];
    if (kin_trial_missing(present, map ? "the session's marker map does not name them" : "built-in marker names", why,
                          sizeof why)) {
        int drc = decode_markers(j, cx);
        if (drc > 0)
            return pl_fail(err, PL_ENOMEM, "out of memory for markers");
        return drc ? drc : job_fail(j, "%s", why);
    }
    return 0;
}

/* C3D events of the lead side's foot contact and of the release. */
static int load_events(stage_sql *s, kin_trial_job *j, pl_err *err)
{
    sqlite3_stmt *st = Q(s, KQ_EVENTS);
    sqlite3_bind_int64(st, 1, j->id);
    const char *lead = j->left ? "Right" : "Left";
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(st, 0);
        const char *ctx = (const char *)sqlite3_column_text(st, 1);
        long long f = sqlite3_column_int64(st, 2);
        kin_events_c3d_label_kind kind;
        if (f < 0 || (size_t)f >= j->n || kin_events_c3d_label(label, ctx, lead, &kind))
            continue;
        if (kind == KIN_EVENTS_C3D_LABEL_FOOT_CONTACT && !j->has_fc_event) {
            j->has_fc_event = 1;
            j->fc_event_frame = (size_t)f;
        } else if (kind == KIN_EVENTS_C3D_LABEL_RELEASE && !j->has_release) {
            j->has_release = 1;
            j->release_frame = (size_t)f;
        }
    }
    int rc = read_end(st, r, "reading C3D events", err);
    sqlite3_reset(st);
    return rc;
}

/* A trial without the markers MODEL.md 2 needs: its segment poses (013_poses.sql), when the
 * throwing side's trunk, upper arm, forearm and hand are all there (kin_trial_poses).  Returns
 * 0 with j->pose filled (and the markers' failure cleared), -1 leaving the failure as it is
 * when the poses are not there, a pl_code for database or memory trouble.  A pose row whose
 * samples do not decode to the trial's frames is passed over. */
static int load_poses(stage_sql *s, blob_ctx *cx, kin_trial_job *j, pl_err *err)
{
    size_t n = j->n, nrows = 0, cap = 0;
    char **label = NULL;
    float **samples = NULL;
    sqlite3_stmt *st = Q(s, KQ_POSES);
    sqlite3_bind_int64(st, 1, j->id);
    int rc = 0, r;
    while (!rc && (r = sqlite3_step(st)) == SQLITE_ROW) {
        const char *l = (const char *)sqlite3_column_text(st, 0);
        if (!l || db_column_series_count(st, 1, 4) != n * 13)
            continue;
        if (nrows == cap) {
            size_t nc = cap ? 2 * cap : 16;
            char **nl = realloc(label, nc * sizeof *nl);
            if (nl)
                label = nl;
            float **ns = nl ? realloc(samples, nc * sizeof *ns) : NULL;
            if (ns)
                samples = ns;
            if (!nl || !ns) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for segment poses");
                break;
            }
            cap = nc;
        }
        float *b = malloc((n ? n : 1) * 13 * sizeof *b);
        char *lc = strdup(l);
        if (!b || !lc) {
            free(b);
            free(lc);
            rc = pl_fail(err, PL_ENOMEM, "out of memory for segment poses");
            break;
        }
        if (blob_decode_f32_cx(cx, sqlite3_column_blob(st, 1), (size_t)sqlite3_column_bytes(st, 1), n * 13, b) != BLOB_OK) {
            free(b);
            free(lc);
            continue;
        }
        label[nrows] = lc;
        samples[nrows++] = b;
    }
    if (!rc)
        rc = read_end(st, r, "reading segment poses", err);
    sqlite3_reset(st);
    int got = 1;
    if (!rc) {
        got = kin_trial_poses(&j->p->pose_map, j->left, n, (const char *const *)label, (const float *const *)samples,
                              nrows, j->pose, &j->pelvis, &j->mk[KIN_TRIAL_TM_LHEE], &j->mk[KIN_TRIAL_TM_LTOE]);
        if (got < 0)
            rc = pl_fail(err, PL_ENOMEM, "out of memory for segment poses");
    }
    for (size_t k = 0; k < nrows; k++) {
        free(label[k]);
        free(samples[k]);
    }
    free(label);
    free(samples);
    if (rc)
        return rc;
    if (got)
        return -1;
    j->failed = 0;
    j->reason[0] = '\0';
    return 0;
}

/* One analog channel (chan1 1-based), or NULL when it is absent or does not decode; a read
 * error sets *rc (a pl_code, err filled). */
static double *load_channel(stage_sql *s, blob_ctx *cx, long long trial, long long chan1, size_t *n, int *rc, pl_err *err)
{
    sqlite3_stmt *st = Q(s, KQ_ANALOG);
    sqlite3_bind_int64(st, 1, trial);
    sqlite3_bind_int64(st, 2, chan1 - 1);
    double *v = NULL;
    int r = sqlite3_step(st);
    if (r != SQLITE_ROW && !*rc)
        *rc = read_end(st, r, "reading analog channels", err);
    if (r == SQLITE_ROW) {
        size_t ns = (size_t)sqlite3_column_int64(st, 0);
        if (ns > 0 && (v = malloc(ns * sizeof *v))) {
            if (blob_decode_cx(cx, sqlite3_column_blob(st, 1), (size_t)sqlite3_column_bytes(st, 1), ns, v) == BLOB_OK) {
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

/* The force plates of a pitch (kin/plates.h): each plate's channels, calibration matrix and
 * corners read into arrays, then kin_plates_feet gives the lead-foot plate's vertical force
 * (when the analog rate is a whole multiple of the point rate: foot contact is searched
 * frame by frame) and every plate's lab ground reaction force under the feet.  A plate that
 * cannot be read is left out; at most KIN_MAX_PLATES plates are considered. */
static int load_plates(stage_sql *s, blob_ctx *cx, kin_trial_job *j, double analog_rate, pl_err *err)
{
    if (!(analog_rate > 0))
        return PL_OK;
    double ratio = j->rate > 0 ? analog_rate / j->rate : 0;
    size_t apf = (size_t)llround(ratio);
    int with_fz = j->rate > 0 && apf >= 1 && !(fabs(ratio - (double)apf) > 1e-6 * ratio);
    sqlite3_stmt *st = Q(s, KQ_PLATES);
    sqlite3_bind_int64(st, 1, j->id);
    kin_plates_plate *pl = calloc(KIN_MAX_PLATES, sizeof *pl);
    double (*cal)[KIN_MAX_CAL] = malloc(KIN_MAX_PLATES * sizeof *cal);
    double (*corners)[12] = malloc(KIN_MAX_PLATES * sizeof *corners);
    long long idx[KIN_MAX_PLATES];
    size_t np = 0;
    int rc = pl && cal && corners ? PL_OK : pl_fail(err, PL_ENOMEM, "out of memory for force plates"), r = SQLITE_DONE;
    while (!rc && np < KIN_MAX_PLATES && (r = sqlite3_step(st)) == SQLITE_ROW) {
        kin_plates_plate *p = &pl[np];
        double chn[KIN_PLATES_MAX_CHANNELS];
        p->n_chan = jsonnum_read((const char *)sqlite3_column_text(st, 2), chn, KIN_PLATES_MAX_CHANNELS);
        if (p->n_chan == 0)
            continue;
        idx[np] = sqlite3_column_int64(st, 0);
        p->type = sqlite3_column_int(st, 1);
        if (jsonnum_read((const char *)sqlite3_column_text(st, 3), corners[np], 12) == 12)
            p->corners = corners[np];
        p->n_cal = jsonnum_read((const char *)sqlite3_column_text(st, 4), cal[np], KIN_MAX_CAL);
        p->cal = p->n_cal ? cal[np] : NULL;
        for (size_t c = 0; c < p->n_chan; c++)
            p->chan[c] = load_channel(s, cx, j->id, (long long)chn[c], &p->n[c], &rc, err);
        np++;
    }
    if (!rc && r != SQLITE_ROW)
        rc = read_end(st, r, "reading force plates", err);
    sqlite3_reset(st);
    kin_plates_result fr;
    if (!rc && kin_plates_feet(pl, np, with_fz, j->p->t.ev.fc_force_threshold_n, &fr))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for force plates");
    if (!rc) {
        if (fr.fz) {
            j->fz = fr.fz;
            j->n_analog = fr.n_fz;
            j->analog_per_frame = apf;
        }
        for (int f = 0; f < 2; f++) {
            j->grf[f] = fr.grf[f];
            if (fr.grf_plate[f] >= 0)
                j->grf_plate[f] = idx[fr.grf_plate[f]];
        }
        j->n_grf = fr.n_grf;
        j->analog_rate = analog_rate;
    }
    for (size_t k = 0; pl && k < np; k++)
        for (size_t c = 0; c < pl[k].n_chan; c++)
            free((double *)pl[k].chan[c]);
    free(pl);
    free(cal);
    free(corners);
    return rc;
}

/* Builds a job for trial row t.  Returns 0 with the job in *out (its failed flag set when the
 * trial's own data make it fail), or a pl_code for database or memory trouble.  With defer
 * the markers stay as bytes for a worker to decode (compute_job), else they are decoded here. */
static int load_job(stage_sql *s, blob_ctx *cx, const trial_row *t, const kin_params *p, const names_map *map, const ghjc_session *g,
                    const char *input_hash, int defer, kin_trial_job **out, pl_err *err)
{
    kin_trial_job *j = calloc(1, sizeof *j);
    *out = j;
    if (!j)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    j->id = t->id;
    j->p = p;
    j->ghjc = g;
    j->rate = t->rate;
    j->is_pitch = !strcmp(t->kind, "pitch");
    j->left = !strcmp(t->throws, "L");
    kin_trial_throw_dir(t->dir, j->left, j->throw_dir);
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
    int rc = load_markers(s, cx, t->id, map, j, err);
    if (!rc && !defer && (rc = decode_markers(j, cx)) > 0)
        return pl_fail(err, PL_ENOMEM, "out of memory for markers");
    if (rc > 0)
        return rc;
    if (rc < 0 && (rc = load_poses(s, cx, j, err)) > 0)
        return rc;
    if (rc < 0)
        return 0;
    j->mass_kg = t->mass_kg;
    j->height_m = t->height_m;
    if (j->is_pitch && !(rc = load_events(s, j, err)))
        rc = load_plates(s, cx, j, t->analog_rate, err);
    return rc;
}

/* The pose_ parameters of 013_poses.sql. */
static int load_pose_params(const stage_params *pp, kin_params *p, pl_err *err)
{
    char labels[1024], axes[64], why[200];
    int rc = stage_param_text(pp, "pose_labels", labels, sizeof labels, err);
    if (!rc)
        rc = stage_param_text(pp, "pose_axes", axes, sizeof axes, err);
    if (rc)
        return pl_fail(err, PL_EDATA, "model parameters pose_labels and pose_axes are needed (text values)");
    if (kin_segpose_map_parse(labels, axes, &p->pose_map, why, sizeof why))
        return pl_fail(err, PL_EDATA, "%s", why);
    static const char *const names[5] = {"pose_trunk_length_m", "pose_trunk_radius_m", "pose_elbow_radius_m",
                                         "pose_wrist_radius_m", "pose_hand_length_m"};
    double v[5];
    for (int k = 0; k < 5; k++) {
        if ((rc = stage_param(pp, names[k], &v[k], err)))
            return rc;
        if (!(v[k] > 0))
            return pl_fail(err, PL_EDATA, "model parameter %s must be positive, not %g", names[k], v[k]);
    }
    p->t.pose_dims = (kin_segpose_dims){v[0], v[1], v[2], v[3], v[4]};
    /* Where poses (and, for RSAA, marker sets without the shoulder cluster) put the landmarks
     * that place the muscle origins, relative to the trial-mean GHJC in T (kin/trial.h). */
    static const char *const lm[3] = {"rsac", "clav", "rsaa"};
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 3; c++) {
            char name[48];
            snprintf(name, sizeof name, "pose_%s_%c_m", lm[k], "xyz"[c]);
            if ((rc = stage_param(pp, name, &p->t.pose_lm[k][c], err)))
                return rc;
        }
    return PL_OK;
}

/* ---- the session's functional GHJC -------------------------------------------------------- */

static int fit_session(stage_sql *s, long long session_id, const trial_row *t, const kin_params *p,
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
    int rc = PL_OK;
    if (session_id) {
        int r;
        sqlite3_bind_int64(Q(s, KQ_CAND), 1, session_id);
        while ((r = sqlite3_step(Q(s, KQ_CAND))) == SQLITE_ROW) {
            if (n < MAX_CANDIDATES) {
                ids[n] = sqlite3_column_int64(Q(s, KQ_CAND), 0);
                frames[n] = sqlite3_column_int64(Q(s, KQ_CAND), 2);
                rates[n++] = sqlite3_column_double(Q(s, KQ_CAND), 3);
            }
            sbuf_addf(&hs, "%s;", (const char *)sqlite3_column_text(Q(s, KQ_CAND), 1));
        }
        rc = read_end(Q(s, KQ_CAND), r, "reading the session's GHJC trials", err);
        sqlite3_reset(Q(s, KQ_CAND));
    }
    if (rc) {
        sbuf_free(&hs);
        return rc;
    }
    hash128_hex(sbuf_str(&hs), hs.len, g->inputs_hash);
    sbuf_free(&hs);
    for (size_t c = 0; c < n; c++) {
        trial_row ct = *t;
        ct.frames = frames[c];
        ct.rate = rates[c];
        ct.id = ids[c];
        snprintf(ct.kind, sizeof ct.kind, "rom"); /* no events are needed for the fit */
        kin_trial_job *j = NULL;
        rc = load_job(s, NULL, &ct, p, map, NULL, "", 0, &j, err);
        if (rc) {
            job_free(j);
            return rc;
        }
        char why[sizeof j->reason] = "";
        kin_ghjc_fit fit;
        int frc = -1;
        if (j->failed) {
            snprintf(why, sizeof why, "%s", j->reason);
        } else {
            kin_trial_ws *ws = NULL;
            kin_trial_input in;
            job_input(j, &in);
            if (kin_trial_ws_alloc(&ws)) {
                job_free(j);
                return pl_fail(err, PL_ENOMEM, "out of memory");
            }
            frc = kin_trial_ghjc_fit(&p->t, &in, ws, &fit, why, sizeof why);
            kin_trial_ws_free(ws);
        }
        if (frc == 0) {
            g->fit.functional = 1;
            memcpy(g->fit.centre, fit.centre, sizeof g->fit.centre);
            g->trial_id = ids[c];
            g->rms = fit.rms;
            g->rcond = fit.rcond;
            job_free(j);
            return PL_OK;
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

/* A series the worker encoded (compute_job) is bound as it is, else `otherwise` binds it. */
#define bind_enc(st, i, j, k, otherwise)                                                                     \
    ((j)->enc[k] ? sqlite3_bind_blob64((st), (i), (j)->enc[k], (sqlite3_uint64)(j)->enc_len[k], SQLITE_STATIC) \
                 : (otherwise))

/* One trial_event row of job j: event `name` at ev's frame (time, cycle percentage pct, how
 * it was found, whether estimated) with the angles and their rates there. */
static int store_event(sqlite3 *db, sqlite3_stmt *st, const kin_trial_job *j, const char *name, const kin_events *ev,
                       double pct, int estimated, pl_err *err)
{
    sqlite3_bind_int64(st, 1, j->id);
    sqlite3_bind_text(st, 2, name, -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)ev->frame);
    sqlite3_bind_double(st, 4, (double)ev->frame / j->rate);
    sqlite3_bind_double(st, 5, pct);
    sqlite3_bind_text(st, 6, kin_events_method_name(ev->method), -1, SQLITE_STATIC);
    sqlite3_bind_int(st, 7, estimated);
    for (int a = 0; a < KIN_NANG; a++) {
        db_bind_real(st, 8 + a, j->r.q[ev->frame * KIN_NQ + 3 + (size_t)a]);
        db_bind_real(st, 8 + KIN_NANG + a, j->r.qd[ev->frame * KIN_NQ + 3 + (size_t)a]);
    }
    return db_step_reset(db, st, "storing trial_event", err);
}

/* Stores job j in one transaction.  With recheck (kin_stored.sql; NULL under --force), a
 * trial whose stored input hash already equals j's, stored meanwhile by another pitchlab, is
 * left as it is and *skipped set: the check runs inside the write transaction, so of two
 * processes computing the same trial exactly one stores it. */
static int store_job(sqlite3 *db, stage_sql *s, const kin_trial_job *j, const kin_params *p, sqlite3_stmt *recheck, int *skipped,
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
    for (size_t k = 0; !rc && k < stage_sql_count(s, KQ_DELETE); k++) {
        sqlite3_stmt *del = stage_sql_at(s, KQ_DELETE, k);
        sqlite3_bind_int64(del, 1, j->id);
        rc = db_step_reset(db, del, "removing earlier kinematics", err);
    }
    sqlite3_stmt *st = Q(s, KQ_INS_KIN);
    if (!rc) {
        sqlite3_bind_int64(st, 1, j->id);
        sqlite3_bind_text(st, 2, j->r.failed ? "failed" : "ok", -1, SQLITE_STATIC);
        db_bind_text(st, 3, j->r.failed ? j->r.reason : NULL);
        if (!j->r.failed) {
            sqlite3_bind_text(st, 4, !j->is_pitch ? "not_pitch" : j->r.events_ok ? "ok" : "missing", -1, SQLITE_STATIC);
            db_bind_text(st, 5, j->is_pitch && !j->r.events_ok ? j->r.events_reason : NULL);
        }
        sqlite3_bind_int64(st, 6, (sqlite3_int64)j->n);
        db_bind_real(st, 7, j->rate);
        sqlite3_bind_int(st, 8, j->left);
        if (!j->r.failed) {
            int fun = j->r.ghjc_functional;
            if (!j->pose[0])
                sqlite3_bind_text(st, 9, fun ? "functional" : "offset", -1, SQLITE_STATIC);
            if (fun) {
                sqlite3_bind_int64(st, 10, j->ghjc->trial_id);
                db_bind_real(st, 12, j->ghjc->rms);
                db_bind_real(st, 13, j->ghjc->rcond);
            }
            if (j->pose[0])
                sqlite3_bind_text(st, 11,
                                  p->pose_map.axes == KIN_SEGPOSE_AXES_MODEL
                                      ? "segment poses (pose_axes model): the GHJC is the upper-arm pose's origin"
                                      : "segment poses (pose_axes xright_yanterior_zproximal): the GHJC is the "
                                        "upper-arm pose's origin",
                                  -1, SQLITE_STATIC);
            else if (j->r.no_cluster)
                sqlite3_bind_text(st, 11, "no shoulder cluster (RSAA, RSPC absent): the GHJC is the MODEL.md 2 offset "
                                  "from RSAC along -Z_T", -1, SQLITE_STATIC);
            else
                db_bind_text(st, 11, j->ghjc ? j->ghjc->note : NULL);
            sqlite3_bind_int64(st, 14, (sqlite3_int64)j->r.gaps.gaps_filled);
            sqlite3_bind_int64(st, 15, (sqlite3_int64)j->r.gaps.frames_filled);
            sqlite3_bind_int64(st, 16, (sqlite3_int64)j->r.gaps.gaps_left);
            sqlite3_bind_int64(st, 17, (sqlite3_int64)j->r.gaps.frames_left);
            sqlite3_bind_int64(st, 18, (sqlite3_int64)j->r.frames_invalid);
        }
        sqlite3_bind_double(st, 19, p->t.cutoff_hz);
        sqlite3_bind_int(st, 20, p->t.filter_order);
        sqlite3_bind_int64(st, 21, (sqlite3_int64)p->t.max_gap);
        sqlite3_bind_text(st, 22, p->deriv_method, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 23, p->registration, -1, SQLITE_STATIC);
        if (!j->r.failed) {
            for (int k = 0; k < 8; k++)
                db_bind_real(st, 24 + k, j->r.L[k]);
            if (bind_enc(st, 32, j, KE_Q, bind_doubles(st, 32, j->r.q, j->n * KIN_NQ, KIN_NQ)) ||
                bind_enc(st, 33, j, KE_QD, bind_doubles(st, 33, j->r.qd, j->n * KIN_NQ, KIN_NQ)) ||
                bind_enc(st, 34, j, KE_QDD, bind_doubles(st, 34, j->r.qdd, j->n * KIN_NQ, KIN_NQ)) ||
                bind_enc(st, 35, j, KE_OMEGA, bind_doubles(st, 35, j->r.omega, j->n * KIN_NSEG * 3, KIN_NSEG * 3)) ||
                bind_enc(st, 36, j, KE_VALID,
                         j->r.valid ? db_bind_bytes(st, 36, j->r.valid, j->n) : sqlite3_bind_null(st, 36)))
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding trial %lld's kinematics", j->id);
            if (j->r.events_ok) {
                db_bind_real(st, 37, j->r.peak_ir);
                db_bind_real(st, 38, j->r.peak_elbow_ext);
            }
        }
        sqlite3_bind_text(st, 39, j->input_hash, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 40, p->param_hash, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 41, p->version, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 42, now, -1, SQLITE_STATIC);
        if (!j->r.failed) {
            if (!rc && bind_enc(st, 43, j, KE_GHJC, bind_doubles(st, 43, j->r.ghjc_path, j->n * 3, 3)))
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding trial %lld's kinematics", j->id);
            for (int k = 0; k < 3; k++)
                db_bind_real(st, 44 + k, j->r.ghjc_trunk[k]);
            for (int k = 0; j->r.has_landmarks && k < 3; k++) {
                db_bind_real(st, 47 + k, j->r.rsac[k]);
                db_bind_real(st, 50 + k, j->r.clav[k]);
                db_bind_real(st, 53 + k, j->r.rsaa[k]);
            }
            db_bind_text(st, 56, j->r.landmark_note);
        }
        if (!rc)
            rc = db_step_reset(db, st, "storing trial_kinematics", err);
        else {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
        }
    }
    for (int e = 0; !rc && !j->r.failed && j->r.events_ok && e < KIN_EVENTS_N; e++)
        rc = store_event(db, Q(s, KQ_INS_EV), j, kin_events_name((kin_events_id)e), &j->r.ev.ev[e], j->r.pct[e],
                         j->r.ev.ev[e].estimated, err);
    for (int e = 0; !rc && !j->r.failed && j->r.events_ok && e < KIN_EVENTS_FOOT_N; e++)
        if (j->r.foot.ev[e].found)
            rc = store_event(db, Q(s, KQ_INS_EV), j, kin_events_foot_event_name((kin_events_foot_event_id)e),
                             &j->r.foot.ev[e], j->r.foot_pct[e], 0, err);
    if (!rc && !j->r.failed && j->r.events_ok && j->r.has_lower) {
        st = Q(s, KQ_INS_LB);
        sqlite3_bind_int64(st, 1, j->id);
        sqlite3_bind_text(st, 2, j->r.lb.fp_is_fp100 ? "FP100" : "FC", -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 3, (sqlite3_int64)j->r.lb.fp_frame);
        db_bind_real(st, 4, j->height_m);
        db_bind_real(st, 5, j->mass_kg);
        db_bind_real(st, 6, j->r.lb.stride);
        db_bind_real(st, 7, j->r.lb.stride_angle);
        for (int k = 0; k < 3; k++)
            db_bind_real(st, 8 + k, j->r.lb.pelvis[k]);
        db_bind_real(st, 11, j->r.lb.sep_fp);
        db_bind_real(st, 12, j->r.lb.sep_max);
        for (int f = 0; f < 2; f++) {
            int c = 13 + 6 * f;
            if (!j->r.lb.has_peak[f])
                continue;
            const kin_lower_peaks *pk = &j->r.lb.peak[f];
            sqlite3_bind_int64(st, c, j->grf_plate[f]);
            db_bind_real(st, c + 1, pk->x_max);
            db_bind_real(st, c + 2, pk->y_max);
            db_bind_real(st, c + 3, pk->z_max);
            db_bind_real(st, c + 4, pk->mag_max);
            db_bind_real(st, c + 5, pk->rfd_max);
        }
        sqlite3_bind_double(st, 25, p->t.grf_cutoff_hz);
        for (int f = 0; f < 2; f++)
            if (j->r.lb.has_peak[f])
                db_bind_real(st, 26 + f, j->r.lb.peak[f].angle_at_mag);
        db_bind_real(st, 28, j->r.lb.pelvis_vel_max);
        db_bind_real(st, 29, j->r.lb.pelvis_to_torso_s);
        const kin_com_result *cr = &j->r.lb.com;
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
    if (!rc && !j->r.failed && j->r.events_ok) {
        st = Q(s, KQ_INS_CYC);
        rc = db_cycle_points(db, p->t.cycle_points, err);
        if (!rc) {
            sqlite3_bind_int64(st, 1, j->id);
            sqlite3_bind_int64(st, 2, (sqlite3_int64)p->t.cycle_points);
            if (bind_enc(st, 3, j, KE_CYCLE,
                         db_bind_series(st, 3, j->r.cycle, p->t.cycle_points * 2 * KIN_NANG, 2 * KIN_NANG))) {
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

/* The worker's part of job seq (base/pool.h): the job waits in slot seq % window. */
static int run_job(void *arg, size_t seq, size_t worker);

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

static void report_job(const compute_kin_options *o, const kin_trial_job *j)
{
    if (!o->msg)
        return;
    if (j->r.failed)
        fprintf(o->msg, "trial %lld (%s): %s\n", j->id, j->path, j->r.reason);
    else if (j->is_pitch && !j->r.events_ok)
        fprintf(o->msg, "trial %lld (%s): kinematics stored; no pitch cycle: %s\n", j->id, j->path, j->r.events_reason);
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
    stage_sql *s;
    int stored_ok;             /* the last trial stored_hash_now read has status 'ok' */
    int file_checked;          /* db_quick_check ran (once per run, see store_next) */
    trial_row *rows;           /* the work list, read whole before any write (see compute_kin) */
    size_t n_rows, next_row;
    pool *workers;             /* base/pool.h: jobs computed in order of hand-in */
    kin_trial_job **slots;           /* slot seq % window: job seq, handed in by the reader */
    size_t window;
    kin_trial_ws **ws;         /* one per worker */
    kin_trial_ws *own_ws;      /* this thread's, for a trial computed from its poses (store_next) */
    blob_ctx **cx;             /* a codec context per worker, and the last one the reader's */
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
    sqlite3_bind_int64(Q(b->s, KQ_STORED), 1, id);
    int r = sqlite3_step(Q(b->s, KQ_STORED));
    const char *h = r == SQLITE_ROW ? (const char *)sqlite3_column_text(Q(b->s, KQ_STORED), 0) : NULL;
    const char *status = r == SQLITE_ROW ? (const char *)sqlite3_column_text(Q(b->s, KQ_STORED), 1) : NULL;
    b->stored_ok = status && !strcmp(status, "ok");
    snprintf(buf, n, "%s", h ? h : "");
    int rc = r == SQLITE_ROW || r == SQLITE_DONE ? PL_OK : db_fail(b->db, "reading stored kinematics", err);
    sqlite3_reset(Q(b->s, KQ_STORED));
    return rc;
}

static int run_job(void *arg, size_t seq, size_t worker)
{
    batch *b = arg;
    compute_job(b->slots[seq % b->window], b->ws[worker], b->cx[worker]);
    return 0;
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
            rc = load_map(b->s, t.map_id, &b->map, &b->map_text, err);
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
                rc = fit_session(b->s, t.session_id, &t, &b->p, b->map, g, err);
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
        kin_trial_job *j = NULL;
        rc = load_job(b->s, b->cx[b->workers ? pool_threads(b->workers) : 0], &t, &b->p, b->map, g, ih, 1, &j, err);
        if (rc) {
            job_free(j);
            free(t.path);
            return rc;
        }
        j->path = t.path;
        b->slots[b->handed % b->window] = j;
        size_t seq;
        int prc = pool_submit(b->workers, run_job, b, 0, &seq);
        if (prc != POOL_OK) {
            b->slots[b->handed % b->window] = NULL;
            job_free(j);
            return pl_fail(err, PL_ENOMEM, "handing a trial to the workers: %s", pool_strerror(prc));
        }
        b->handed++;
        return PL_OK;
    }
}

/* Waits for the oldest handed-in job and stores it. */
static int store_next(batch *b, pl_err *err)
{
    size_t seq;
    int status;
    int prc = pool_next(b->workers, &seq, &status);
    if (prc != POOL_OK) /* store_next runs only while jobs are pending */
        return pl_fail(err, PL_EDATA, "the compute threads: %s", pool_strerror(prc));
    kin_trial_job *j = b->slots[seq % b->window];
    b->slots[seq % b->window] = NULL;
    pl_err werr;
    pl_clear(&werr);
    int skipped = 0;
    int rc = PL_OK;
    if (j->oom) {
        job_free(j);
        return pl_fail(err, PL_ENOMEM, "out of memory for markers");
    }
    if (j->need_poses) {
        /* A marker did not decode: the trial's segment poses are tried, as for a trial without
         * markers (load_job), and it is computed here from them, or stays failed. */
        size_t nws = pool_threads(b->workers);
        int prc2 = load_poses(b->s, b->cx[nws], j, err);
        if (prc2 > 0) {
            job_free(j);
            return prc2;
        }
        if (!b->own_ws && kin_trial_ws_alloc(&b->own_ws)) {
            job_free(j);
            return pl_fail(err, PL_ENOMEM, "out of memory for the workers' workspaces");
        }
        j->need_poses = 0;
        compute_job(j, b->own_ws, b->cx[nws]);
    }
    if (j->r.failed && !b->file_checked) {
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
        rc = store_job(b->db, b->s, j, &b->p, b->o->force ? NULL : Q(b->s, KQ_STORED), &skipped, &werr);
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
        if (j->r.failed) {
            b->st->failed++;
        } else {
            b->st->computed++;
            b->st->frames += j->n;
            if (j->is_pitch && !j->r.events_ok)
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
    stage_params *pp = NULL;
    int rc = stage_params_open(db, &pp, err);
    if (!rc)
        rc = load_params(pp, &b->p, err);
    if (!rc)
        rc = load_pose_params(pp, &b->p, err);
    stage_params_close(pp);
    if (!rc)
        rc = stage_sql_open(db, kin_queries, KQ_N, &b->s, err);
    if (!rc && o->trial_id > 0)
        sqlite3_bind_int64(Q(b->s, KQ_TRIALS), 1, o->trial_id);
    if (!rc) {
        sqlite3_bind_int64(Q(b->s, KQ_TRIALS), 2, o->shard.n);
        sqlite3_bind_int64(Q(b->s, KQ_TRIALS), 3, o->shard.k);
    }
    /* The work list is read whole and the statement reset before the first trial is stored:
     * a statement still reading would hold its snapshot across BEGIN IMMEDIATE, and once
     * another pitchlab committed, SQLite could only answer SQLITE_BUSY_SNAPSHOT, which no
     * busy timeout waits out. */
    size_t cap = 0;
    int step = SQLITE_DONE;
    while (!rc && (step = sqlite3_step(Q(b->s, KQ_TRIALS))) == SQLITE_ROW) {
        if (b->n_rows == cap) {
            cap = cap ? 2 * cap : 256;
            trial_row *nr = realloc(b->rows, cap * sizeof *nr);
            if (!nr) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for the list of trials");
                break;
            }
            b->rows = nr;
        }
        if (read_row(Q(b->s, KQ_TRIALS), &b->rows[b->n_rows]))
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the list of trials");
        else
            b->n_rows++;
    }
    if (!rc && step != SQLITE_DONE)
        rc = db_fail(db, "reading trials", err);
    if (b->s)
        sqlite3_reset(Q(b->s, KQ_TRIALS));
    size_t total = b->n_rows;
    if (!rc && o->trial_id > 0 && total == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "no trial %lld", o->trial_id);
    st->trials = total;

    int jobs = o->jobs > 0 ? (o->jobs > KIN_MAX_JOBS ? KIN_MAX_JOBS : o->jobs) : ncores();
    b->window = (size_t)jobs * KIN_WINDOW_PER_JOB;
    if (!rc) {
        int prc = pool_open((size_t)jobs, b->window, 0, &b->workers);
        if (prc != POOL_OK)
            rc = pl_fail(err, PL_ENOMEM, "cannot start the compute threads: %s", pool_strerror(prc));
    }
    size_t nws = b->workers ? pool_threads(b->workers) : 0;
    if (!rc && (!(b->slots = calloc(b->window, sizeof *b->slots)) || !(b->ws = calloc(nws, sizeof *b->ws))))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < nws; k++)
        if (kin_trial_ws_alloc(&b->ws[k]))
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the workers' workspaces");
    if (!rc && !(b->cx = calloc(nws + 1, sizeof *b->cx)))
        rc = pl_fail(err, PL_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k <= nws; k++)
        if (blob_ctx_open(&b->cx[k]) != BLOB_OK)
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the codec contexts");

    /* The WAL checkpointed every 64 MiB (base/db.h) on a thread of its own, so this thread,
     * the only writer, does not stop for the copying and syncing (base/db_ckpt.h). */
    db_ckpt *ckpt = NULL;
    if (!rc)
        rc = db_ckpt_start(db, DB_BULK_CHECKPOINT_BYTES, &ckpt, err);
    progress_start(&b->bar, o->progress ? o->msg : NULL, "compute", total);
    int more = 1;
    while (!rc && (more || b->stored < b->handed)) {
        if (more && pool_room(b->workers, 0)) {
            rc = hand_in_next(b, &more, err);
        } else {
            rc = store_next(b, err);
            if (!rc)
                rc = db_ckpt_check(ckpt, err); /* a failed checkpoint stops the stage */
        }
    }
    progress_end(&b->bar);
    int crc = db_ckpt_stop(ckpt, NULL, rc ? NULL : err);
    if (!rc)
        rc = crc;

    pool_close(b->workers);
    for (size_t k = 0; b->slots && k < b->window; k++)
        job_free(b->slots[k]);
    free(b->slots);
    for (size_t k = 0; b->ws && k < nws; k++)
        kin_trial_ws_free(b->ws[k]);
    free(b->ws);
    kin_trial_ws_free(b->own_ws);
    for (size_t k = 0; b->cx && k <= nws; k++)
        blob_ctx_close(b->cx[k]);
    free(b->cx);
    for (size_t k = 0; k < b->n_sessions; k++)
        free(b->sessions[k]);
    free(b->sessions);
    names_map_free(b->map);
    sbuf_free(&b->map_text);
    stage_sql_close(b->s);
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
    int rc = stage_prepare(db, "sql/queries/kin_export.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial_id);
    int r = sqlite3_step(st);
    if (r != SQLITE_ROW) {
        rc = r == SQLITE_DONE ? pl_fail(err, PL_ENOTFOUND, "trial %lld has no kinematics (run: pitchlab compute)", trial_id)
                              : read_end(st, r, "reading kinematics", err);
        sqlite3_finalize(st);
        return rc;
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
