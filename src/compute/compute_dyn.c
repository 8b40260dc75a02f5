/* compute_dyn.c - the dynamics stage (compute_dyn.h; MODEL.md 3-5, 7).
 *
 * The calling thread reads trial after trial: for each, what every model shares (the
 * kinematics' BLOBs, the trial-mean GHJC and landmarks they stored (016_kin_landmarks.sql),
 * events, the pitcher's anthropometrics); no marker is read.  It hands each trial to a worker
 * thread, which computes its (trial, model) pairs with the leaf dyn_trial_compute
 * (src/dyn/trial.h: the arm, both engines on every frame, joint loads and powers, the pitch
 * cycle, peaks and energies) and encodes their BLOBs, while the calling thread reads the next
 * trials and writes the finished ones, in trial order, each trial's pairs in one transaction.  Everything that can fail for the
 * trial's own data fails before the transaction begins, so a failed pair leaves only its
 * 'failed' row. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compute/compute_dyn.h"
#include "base/blob.h"
#include "base/db.h"
#include "base/db_ckpt.h"
#include "base/hash.h"
#include "base/pool.h"
#include "base/progress.h"
#include "base/stage.h"
#include "base/version.h"
#include "dyn/loads.h"
#include "dyn/model.h"
#include "dyn/muscle.h"
#include "dyn/trial.h"
#include "kin/cardan.h"

#define NQ DYN_MODEL_ARM_NCOORD     /* 13 skeletal coordinates, the order of 003_kinematics.sql */
#define NM DYN_MODEL_ARM_NMUSCLE    /* 5 muscle elements */
#define NCYC DYN_TRIAL_NCYC   /* coordinates of cycle_moment / event_moment */
#define NKIND (2 + NM)        /* net, drive, one per muscle */
#define NCYCCOL DYN_TRIAL_NCYCCOL
#define NANG 10               /* angles of the export: coordinates 3..12 */
#define NLOAD DYN_LOADS_NVAL   /* 36 joint-load components (schema/007_loads.sql) */
#define NPOW DYN_LOADS_NPOWER   /* 6 joint powers */
#define NFIELD 5              /* the field's names of five load components (export) */
#define NEXPORT (NANG * (2 + NM) + 3 + 3 * NM + NLOAD + NFIELD)
#define DYN_MAX_FRAMES 10000000u
#define DYN_MAX_JOBS 64
#define DYN_TRIALS_PER_JOB 4 /* trials in flight per worker thread */

static const char *const coord_names[NQ] = {
    "trunk_x",      "trunk_y",       "trunk_z",       "trunk_tilt",       "trunk_lean",
    "trunk_rotation", "gh_abduction", "gh_horizontal_abduction", "gh_rotation", "elbow_flexion",
    "wrist_flexion", "wrist_ulnar_deviation", "wrist_pronation"};
static const char *const muscle_names[NM] = {"biceps", "triceps", "deltoid", "pectoralis_major",
                                             "infraspinatus"};
static const char *const event_names[4] = {"FC", "MER", "BR", "MIR"};
static const char *const joint_names[DYN_LOADS_NJOINT] = {"shoulder", "elbow", "wrist"};

/* The name of load component k (loads.h order): <joint>_[prox_]<force|moment>_<axis>_<unit>. */
static void load_name(size_t k, char *out, size_t size)
{
    const size_t j = k / DYN_LOADS_NCOMP, c = k % DYN_LOADS_NCOMP;
    const int moment = (c % 6) >= 3;
    snprintf(out, size, "%s_%s%s_%c_%s", joint_names[j], c >= 6 ? "prox_" : "", moment ? "moment" : "force",
             "xyz"[c % 3], moment ? "nm" : "n");
}

/* The field's names for five components (MODEL.md 4b), in export order. */
static const struct { const char *name; size_t comp; } field_loads[NFIELD] = {
    {"elbow_varus_moment_nm", DYN_LOADS_ELBOW * DYN_LOADS_NCOMP + 3},
    {"elbow_compressive_force_n", DYN_LOADS_ELBOW * DYN_LOADS_NCOMP + 2},
    {"shoulder_compressive_force_n", DYN_LOADS_SHOULDER * DYN_LOADS_NCOMP + 2},
    {"shoulder_anterior_force_n", DYN_LOADS_SHOULDER * DYN_LOADS_NCOMP + 0},
    {"shoulder_internal_rotation_moment_nm", DYN_LOADS_SHOULDER * DYN_LOADS_NCOMP + 5},
};

/* ---- parameters ------------------------------------------------------------------------- */

typedef struct dyn_params {
    dyn_trial_params t;        /* what the leaf uses */
    char table[16];
    double tol;
    int ghjc_path;             /* 1: the arm's base follows the stored GHJC path */
    double spline_cutoff_hz;   /* for the path's derivatives under deriv_method spline */
    char muscle_set[64];       /* model_param muscle_set, or the caller's override */
    char param_hash[33];
    const char *version;
} dyn_params;

static int load_params(const stage_params *pp, dyn_params *p, pl_err *err)
{
    double ball_l, ball_n, ghjc_path, points;
    struct { const char *name; double *v; } num[] = {
        {"gravity", &p->t.gravity},
        {"ball_mass_kg", &p->t.ball_mass},
        {"ball_mass_lagrange", &ball_l},
        {"ball_mass_newton", &ball_n},
        {"ghjc_path", &ghjc_path},
        {"cycle_points", &points},
        {"muscle_stress_n_per_cm2", &p->t.law_in.sigma_n_cm2},
        {"muscle_k1_strain", &p->t.law_in.passive_strain},
        {"muscle_k2_strain", &p->t.law_in.active_strain},
        {"muscle_vmax_lengths_per_s", &p->t.law_in.vmax_rest_per_s},
        {"hill_shortening_a", &p->t.law_in.hill_short},
        {"hill_lengthening_max", &p->t.law_in.hill_len_max},
        {"hill_lengthening_b", &p->t.law_in.hill_len},
        {"muscle_rest_reference_upper_arm_m", &p->t.rest_ref},
        {"muscle_biceps_insertion_z_m", &p->t.bi_z},
        {"muscle_triceps_insertion_z_m", &p->t.tri_z},
        {"muscle_deltoid_insertion_y_m", &p->t.delt_y},
        {"muscle_deltoid_insertion_z_l4", &p->t.delt_z},
        {"muscle_pectoralis_major_insertion_x_m", &p->t.pec_x},
        {"muscle_pectoralis_major_insertion_z_l4", &p->t.pec_z},
        {"muscle_infraspinatus_origin_x_m", &p->t.infra_o[0]},
        {"muscle_infraspinatus_origin_y_m", &p->t.infra_o[1]},
        {"muscle_infraspinatus_origin_z_m", &p->t.infra_o[2]},
        {"muscle_infraspinatus_insertion_x_m", &p->t.infra_i[0]},
        {"muscle_infraspinatus_insertion_y_m", &p->t.infra_i[1]},
        {"dyn_check_tolerance", &p->tol},
    };
    for (size_t i = 0; i < sizeof num / sizeof num[0]; i++) {
        int rc = stage_param(pp, num[i].name, num[i].v, err);
        if (rc)
            return rc;
    }
    char name[96];
    for (size_t k = 0; k < NM; k++) {
        snprintf(name, sizeof name, "muscle_%s_pcsa_cm2", muscle_names[k]);
        int rc = stage_param(pp, name, &p->t.pcsa[k], err);
        if (!rc) {
            snprintf(name, sizeof name, "muscle_%s_rest_m", muscle_names[k]);
            rc = stage_param(pp, name, &p->t.rest[k], err);
        }
        if (rc)
            return rc;
    }
    int trc = stage_param_text(pp, "segment_table", p->table, sizeof p->table, err);
    if (trc)
        return trc;
    static const char *const bodies[4] = {"trunk", "upper_arm", "forearm", "hand"};
    for (size_t k = 0; k < 4; k++) {
        snprintf(name, sizeof name, "mass_fraction_%s_%s", bodies[k], p->table);
        if (!stage_param_has(pp, name) || stage_param(pp, name, &p->t.frac[k], err))
            return pl_fail(err, PL_EDATA, "segment_table \"%s\": no model parameter %s", p->table, name);
        if (!(p->t.frac[k] >= 0 && p->t.frac[k] < 1))
            return pl_fail(err, PL_EDATA, "model parameter %s must lie in [0, 1), not %g", name, p->t.frac[k]);
    }
    if (!(p->t.gravity >= 0))
        return pl_fail(err, PL_EDATA, "gravity must be >= 0, not %g", p->t.gravity);
    if (!(p->t.ball_mass >= 0))
        return pl_fail(err, PL_EDATA, "ball_mass_kg must be >= 0, not %g", p->t.ball_mass);
    if ((ball_l != 0 && ball_l != 1) || (ball_n != 0 && ball_n != 1))
        return pl_fail(err, PL_EDATA, "ball_mass_lagrange and ball_mass_newton must be 0 or 1");
    p->t.ball_on[0] = ball_l == 1;
    p->t.ball_on[1] = ball_n == 1;
    if (ghjc_path != 0 && ghjc_path != 1)
        return pl_fail(err, PL_EDATA, "ghjc_path must be 0 or 1, not %g", ghjc_path);
    p->ghjc_path = ghjc_path == 1;
    if (p->ghjc_path) {
        int rc = stage_param(pp, "deriv_spline_cutoff_hz", &p->spline_cutoff_hz, err);
        if (rc)
            return rc;
    }
    if (points < 2 || points > 100001 || points != floor(points))
        return pl_fail(err, PL_EDATA, "cycle_points must be a whole number 2..100001, not %g", points);
    p->t.cycle_points = (size_t)points;
    if (!(p->t.rest_ref >= 0))
        return pl_fail(err, PL_EDATA, "muscle_rest_reference_upper_arm_m must be >= 0, not %g", p->t.rest_ref);
    if (!(p->tol > 0))
        return pl_fail(err, PL_EDATA, "dyn_check_tolerance must be positive, not %g", p->tol);
    /* One check of the laws with unit lengths catches every constant that would fail each trial. */
    for (size_t k = 0; k < NM; k++) {
        dyn_muscle_default_in in = p->t.law_in;
        in.pcsa_cm2 = p->t.pcsa[k];
        in.rest_length = p->t.rest[k];
        dyn_muscle_law law;
        int mrc = dyn_muscle_defaults(&in, &law);
        if (mrc)
            return pl_fail(err, PL_EDATA, "muscle %s constants: %s", muscle_names[k], dyn_muscle_strerror(mrc));
    }
    const char *set = stage_param_str(pp, "muscle_set");
    snprintf(p->muscle_set, sizeof p->muscle_set, "%s", set ? set : "default");
    snprintf(p->param_hash, sizeof p->param_hash, "%s", stage_param_hash(pp));
    p->version = pitchlab_version();
    return PL_OK;
}

/* Reads every model parameter once (base/stage.h) into p. */
static int read_params(sqlite3 *db, dyn_params *p, pl_err *err)
{
    stage_params *pp = NULL;
    int rc = stage_params_open(db, &pp, err);
    if (!rc)
        rc = load_params(pp, p, err);
    stage_params_close(pp);
    return rc;
}

/* Reads the constants of the named muscle_param_set into p (nothing for "default").  A set
 * in unknown units (the dissertation's) cannot enter an SI model, so it is refused. */
static int load_muscle_set(sqlite3 *db, const char *set_name, dyn_params *p, pl_err *err)
{
    char name[sizeof p->muscle_set];
    snprintf(name, sizeof name, "%s", set_name);
    memset(p->t.set_has, 0, sizeof p->t.set_has);
    snprintf(p->muscle_set, sizeof p->muscle_set, "%s", name);
    if (!strcmp(name, "default"))
        return PL_OK;
    sqlite3_stmt *st;
    int rc = stage_prepare(db, "sql/queries/explore_muscle_set.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_TRANSIENT);
    int found = 0, unknown = 0, r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        found = 1;
        const char *units = (const char *)sqlite3_column_text(st, 0);
        unknown = unknown || !units || strcmp(units, "SI");
        const char *mname = (const char *)sqlite3_column_text(st, 1);
        for (size_t k = 0; mname && k < NM; k++) {
            if (strcmp(mname, muscle_names[k]))
                continue;
            for (int f = 0; f < 3; f++) {
                p->t.set_has[k][f] = sqlite3_column_type(st, 2 + f) != SQLITE_NULL;
                p->t.set_val[k][f] = sqlite3_column_double(st, 2 + f);
                if (p->t.set_has[k][f] && !(p->t.set_val[k][f] >= 0 && isfinite(p->t.set_val[k][f])))
                    unknown = 2;
            }
        }
    }
    rc = r == SQLITE_DONE ? PL_OK : db_fail(db, "reading the muscle set", err);
    sqlite3_finalize(st);
    if (rc)
        return rc;
    if (!found)
        return pl_fail(err, PL_EDATA, "muscle set \"%s\" does not exist (see table muscle_param_set)", name);
    if (unknown == 2)
        return pl_fail(err, PL_EDATA, "muscle set \"%s\" holds a negative or non-finite constant", name);
    if (unknown)
        return pl_fail(err, PL_EDATA, "muscle set \"%s\" is not in SI units (N/m, N s/m): the model cannot use it",
                       name);
    return PL_OK;
}

/* ---- statements ---------------------------------------------------------------------------- */

/* The stage's statements (base/stage.h), by index. */
enum {
    DQ_TRIALS, DQ_ANTHRO, DQ_KIN, DQ_EVENTS, DQ_STORED, DQ_INS, DQ_INS_CYC, DQ_INS_EV, DQ_INS_LCYC, DQ_INS_LEV,
    DQ_INS_LPEAK, DQ_INS_TLOAD, DQ_DELETE, DQ_N
};
static const char *const dyn_queries[DQ_N] = {
    "sql/queries/dyn_trials.sql",             "sql/queries/dyn_anthro.sql",
    "sql/queries/dyn_kin.sql",                "sql/queries/dyn_events.sql",
    "sql/queries/dyn_stored.sql",             "sql/queries/dyn_insert.sql",
    "sql/queries/dyn_insert_cycle.sql",       "sql/queries/dyn_insert_event.sql",
    "sql/queries/dyn_insert_load_cycle.sql",  "sql/queries/dyn_insert_load_event.sql",
    "sql/queries/dyn_insert_load_peak.sql",   "sql/queries/dyn_insert_trial_load.sql",
    "sql/queries/dyn_delete.sql", /* several statements, run in order */
};
#define Q(s, i) stage_sql_get((s), (i))

/* ---- stored series (blob.h) ------------------------------------------------------------------ */

/* The Lagrangian row's stored series a Newton-Euler row is written relative to
 * (sql/queries/dyn_reference.sql, in its column order; all NULL for the Lagrangian row or
 * when none is stored). */
#define NREF 10
typedef struct dyn_ref {
    unsigned char *b[NREF];
    size_t len[NREF];
} dyn_ref;

static int ref_load(sqlite3 *db, long long trial_id, int model, dyn_ref *ref, pl_err *err)
{
    memset(ref, 0, sizeof *ref);
    if (model != 1)
        return PL_OK;
    sqlite3_stmt *st;
    const char *sql = db_query_text("sql/queries/dyn_reference.sql");
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/dyn_reference.sql");
    int rc = db_prepare(db, sql, &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial_id);
    if (sqlite3_step(st) == SQLITE_ROW)
        for (int k = 0; k < NREF && !rc; k++) {
            size_t len = (size_t)sqlite3_column_bytes(st, k);
            const void *b = sqlite3_column_blob(st, k);
            if (b && len && !(ref->b[k] = malloc(len)))
                rc = pl_fail(err, PL_ENOMEM, "out of memory reading the Lagrangian series of trial %lld", trial_id);
            else if (b && len) {
                memcpy(ref->b[k], b, len);
                ref->len[k] = len;
            }
        }
    sqlite3_finalize(st);
    return rc;
}

static void ref_free(dyn_ref *ref)
{
    for (int k = 0; k < NREF; k++)
        free(ref->b[k]);
}

/* Binds n = frames x columns doubles as a stored series (SQLite takes the encoded copy),
 * relative to reference k of ref. */
static int bind_f64(sqlite3_stmt *st, const char *name, const double *v, size_t n, size_t columns, const dyn_ref *ref,
                    int k)
{
    return db_bind_series_ref(st, sqlite3_bind_parameter_index(st, name), v, n, columns, ref->b[k], ref->len[k]);
}

/* ---- one trial's shared inputs ----------------------------------------------------------------- */

typedef struct trial_row {
    long long id, frames, pitcher_id;
    int has_pitcher, mirrored, is_pitch, events_ok, landmark, spline;
    double rate, L[8];
    int L_null;
    char kin_hash[40], dir[4], pitcher[64];
} trial_row;

typedef struct dyn_inputs {
    size_t n;
    double *q, *qd, *qdd;         /* n x 13 */
    unsigned char *valid;         /* n */
    double mass;                  /* 0: none */
    char mass_source[200];
    double elbow_width, wrist_width; /* NaN: not measured */
    double ghjc[3], rsac[3], clav[3], rsaa[3]; /* trial means, trunk frame */
    const char *ghjc_source;      /* "kinematics" or "path" */
    double *gpath, *gvel, *gacc;  /* with ghjc_path: n x 3, the GHJC in T and its rates */
    size_t ev_frame[4];
    double ev_pct[4];
    int have_events;
    long long fp100;              /* frame of the FP100 event (OBP's foot plant), or -1 */
    double H[9];
} dyn_inputs;

static void inputs_free(dyn_inputs *in)
{
    free(in->q);
    free(in->qd);
    free(in->qdd);
    free(in->valid);
    free(in->gpath);
    free(in->gvel);
    free(in->gacc);
    memset(in, 0, sizeof *in);
}

/* Reads the pitcher's body mass and measured widths.  Returns SQLITE_OK, or SQLite's code
 * when the read failed (a damaged page must not read as "no body mass"). */
static int load_anthro(stage_sql *s, const trial_row *t, dyn_inputs *in)
{
    in->mass = 0;
    in->elbow_width = in->wrist_width = NAN;
    if (!t->has_pitcher)
        return SQLITE_OK;
    sqlite3_stmt *st = Q(s, DQ_ANTHRO);
    sqlite3_bind_int64(st, 1, t->pitcher_id);
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        if (in->mass == 0 && sqlite3_column_type(st, 1) != SQLITE_NULL) {
            double m = sqlite3_column_double(st, 1);
            if (isfinite(m) && m > 0) {
                in->mass = m;
                const char *src = (const char *)sqlite3_column_text(st, 4);
                /* Named by what identifies the row (its date and source), not by its id, which
                 * a merge of shard databases renumbers. */
                const char *on = (const char *)sqlite3_column_text(st, 5);
                snprintf(in->mass_source, sizeof in->mass_source, "anthropometrics measured %s: %s",
                         on ? on : "on no date", src ? src : "");
            }
        }
        if (isnan(in->elbow_width) && sqlite3_column_type(st, 2) != SQLITE_NULL)
            in->elbow_width = sqlite3_column_double(st, 2);
        if (isnan(in->wrist_width) && sqlite3_column_type(st, 3) != SQLITE_NULL)
            in->wrist_width = sqlite3_column_double(st, 3);
    }
    sqlite3_reset(st);
    return r == SQLITE_DONE ? SQLITE_OK : r;
}

static int decode_f64(blob_ctx *cx, sqlite3_stmt *st, int col, size_t n, double **out)
{
    if (sqlite3_column_type(st, col) == SQLITE_NULL || !(*out = malloc(n * NQ * sizeof **out)))
        return -1;
    return blob_decode_cx(cx, sqlite3_column_blob(st, col), (size_t)sqlite3_column_bytes(st, col), n * NQ, *out) ==
                   BLOB_OK
               ? 0
               : -1;
}

/* Reads q, qd, qdd, valid and the landmarks the kinematics stored (016_kin_landmarks.sql),
 * and with ghjc_path the GHJC path in T with its rates (dyn_trial_ghjc_path).  Returns 0, -1
 * with why, or DYN_READ_FAILED when SQLite could not read the row (a damaged page is not
 * "missing kinematics"). */
#define DYN_READ_FAILED 2
static int load_kin(stage_sql *s, blob_ctx *cx, const dyn_params *p, const trial_row *t, const double dir[3], dyn_inputs *in, char *why,
                    size_t nwhy)
{
    sqlite3_stmt *st = Q(s, DQ_KIN);
    sqlite3_bind_int64(st, 1, t->id);
    int rc = -1;
    int step = sqlite3_step(st);
    if (step != SQLITE_ROW && step != SQLITE_DONE) {
        sqlite3_reset(st);
        return DYN_READ_FAILED;
    }
    size_t n = in->n;
    if (step == SQLITE_ROW) {
        rc = decode_f64(cx, st, 0, n, &in->q);
        if (!rc)
            rc = decode_f64(cx, st, 1, n, &in->qd);
        if (!rc)
            rc = decode_f64(cx, st, 2, n, &in->qdd);
        if (!rc) {
            in->valid = malloc(n ? n : 1);
            if (!in->valid)
                rc = -1;
            else if (sqlite3_column_type(st, 3) == SQLITE_NULL ||
                     blob_decode_u8_cx(cx, sqlite3_column_blob(st, 3), (size_t)sqlite3_column_bytes(st, 3), n, in->valid))
                memset(in->valid, 1, n);
        }
    }
    if (rc)
        snprintf(why, nwhy, "kinematics BLOBs q, qd, qdd missing or not %lld frames x 13 values", t->frames);
    /* Columns 4..15: the trial-mean GHJC, RSAC, CLAV, RSAA in T; 16 where they came from. */
    double lm[12];
    int have_lm = 1;
    for (int k = 0; !rc && k < 12; k++) {
        have_lm = have_lm && sqlite3_column_type(st, 4 + k) != SQLITE_NULL;
        lm[k] = sqlite3_column_double(st, 4 + k);
        have_lm = have_lm && isfinite(lm[k]);
    }
    if (!rc && !have_lm) {
        const char *note = (const char *)sqlite3_column_text(st, 16);
        snprintf(why, nwhy, "%s", note ? note : "the kinematics hold no trial-mean GHJC and landmarks (stored before "
                                                "they were; recompute them: pitchlab compute --force)");
        rc = -1;
    }
    if (!rc) {
        memcpy(in->ghjc, &lm[0], sizeof in->ghjc);
        memcpy(in->rsac, &lm[3], sizeof in->rsac);
        memcpy(in->clav, &lm[6], sizeof in->clav);
        memcpy(in->rsaa, &lm[9], sizeof in->rsaa);
        in->ghjc_source = "kinematics";
    }
    double *b = NULL;
    if (!rc && p->ghjc_path) {
        if (sqlite3_column_type(st, 17) == SQLITE_NULL || db_column_series_count(st, 17, 8) != n * 3) {
            snprintf(why, nwhy, "ghjc_path = 1, but the kinematics hold no GHJC path for this trial (recompute them)");
            rc = -1;
        } else if (!(b = malloc((n ? n : 1) * 3 * sizeof *b))) {
            snprintf(why, nwhy, "out of memory for the GHJC path");
            rc = -1;
        } else if (blob_decode_cx(cx, sqlite3_column_blob(st, 17), (size_t)sqlite3_column_bytes(st, 17), n * 3, b) != BLOB_OK) {
            snprintf(why, nwhy, "the kinematics' GHJC path does not decode (recompute them)");
            rc = -1;
        }
    }
    sqlite3_reset(st);
    if (!rc && b) {
        rc = dyn_trial_ghjc_path(b, in->q, n, dir, t->rate, t->spline, p->spline_cutoff_hz, &in->gpath, &in->gvel,
                                 &in->gacc, in->ghjc, why, nwhy);
        if (!rc)
            in->ghjc_source = "path";
    }
    free(b);
    return rc;
}

/* Returns SQLITE_OK, or SQLite's code when the read failed. */
static int load_events(stage_sql *s, const trial_row *t, dyn_inputs *in)
{
    int seen[4] = {0};
    in->fp100 = -1;
    sqlite3_stmt *st = Q(s, DQ_EVENTS);
    sqlite3_bind_int64(st, 1, t->id);
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        const char *e = (const char *)sqlite3_column_text(st, 0);
        long long f = sqlite3_column_int64(st, 1);
        if (e && !strcmp(e, "FP100") && f >= 0 && (size_t)f < in->n)
            in->fp100 = f;
        for (int k = 0; k < 4; k++)
            if (e && !strcmp(e, event_names[k]) && f >= 0 && (size_t)f < in->n) {
                seen[k] = 1;
                in->ev_frame[k] = (size_t)f;
                in->ev_pct[k] = sqlite3_column_double(st, 2);
            }
    }
    sqlite3_reset(st);
    in->have_events = t->events_ok && seen[0] && seen[1] && seen[2] && seen[3];
    return r == SQLITE_DONE ? SQLITE_OK : r;
}

/* The leaf's view of trial t's inputs. */
static void leaf_input(const trial_row *t, const dyn_inputs *in, dyn_trial_input *li)
{
    memset(li, 0, sizeof *li);
    li->n = in->n;
    li->rate = t->rate;
    li->q = in->q;
    li->qd = in->qd;
    li->qdd = in->qdd;
    li->valid = in->valid;
    memcpy(li->H, in->H, sizeof li->H);
    memcpy(li->L, t->L, sizeof li->L);
    li->mass = in->mass;
    li->elbow_width = in->elbow_width;
    li->wrist_width = in->wrist_width;
    memcpy(li->ghjc, in->ghjc, sizeof li->ghjc);
    memcpy(li->rsac, in->rsac, sizeof li->rsac);
    memcpy(li->clav, in->clav, sizeof li->clav);
    memcpy(li->rsaa, in->rsaa, sizeof li->rsaa);
    li->gpath = in->gpath;
    li->gvel = in->gvel;
    li->gacc = in->gacc;
    li->is_pitch = t->is_pitch;
    li->have_events = in->have_events;
    memcpy(li->ev_frame, in->ev_frame, sizeof li->ev_frame);
    memcpy(li->ev_pct, in->ev_pct, sizeof li->ev_pct);
    li->fp100 = in->fp100;
    li->landmark = t->landmark;
}

/* ---- one model's computation (src/dyn/trial.h) --------------------------------------------------- */

static int fail(dyn_trial_result *r, const char *fmt, const char *a)
{
    r->failed = 1;
    snprintf(r->reason, sizeof r->reason, fmt, a);
    return -1;
}

/* A trial without a body mass stops here, naming what the pitcher lacks. */
static int no_mass(const trial_row *t, const dyn_inputs *in, dyn_trial_result *r)
{
    if (in->mass > 0)
        return 0;
    memset(r, 0, sizeof *r);
    r->ball_release = -1;
    if (!t->has_pitcher)
        return fail(r, "%s", "trial is not linked to a pitcher (no trials.csv row), so it has no body mass");
    return fail(r, "pitcher %s has no body mass in anthropometrics (import subjects.csv with a mass "
                   "column): every trial of this pitcher stops here", t->pitcher);
}

/* ---- writing ------------------------------------------------------------------------------------- */

static int step_done(sqlite3 *db, sqlite3_stmt *st, const char *what, pl_err *err)
{
    int rc = sqlite3_step(st) == SQLITE_DONE ? PL_OK : db_fail(db, what, err);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return rc;
}

/* Packs the full per-muscle array (NM x n x NQ) into the stored layout: per frame, each
 * muscle's values on the coordinates it spans, muscles in order, coordinates ascending. */
static double *pack_muscle_q(const dyn_trial_result *r, size_t n, size_t *width)
{
    size_t w = 0;
    for (size_t k = 0; k < NM; k++)
        for (size_t c = 0; c < NQ; c++)
            w += r->spans[k][c] != 0;
    double *out = malloc((n > 0 && w > 0 ? n * w : 1) * sizeof *out);
    if (!out)
        return NULL;
    for (size_t i = 0; i < n; i++) {
        size_t col = 0;
        for (size_t k = 0; k < NM; k++)
            for (size_t c = 0; c < NQ; c++)
                if (r->spans[k][c])
                    out[i * w + col++] = r->mq[(k * n + i) * NQ + c];
    }
    *width = w;
    return out;
}

/* The loads' cycle, event, peak and energy rows of a pair with events (schema/007_loads.sql). */
static int write_loads(sqlite3 *db, stage_sql *s, const dyn_params *p, const trial_row *t, const dyn_inputs *in,
                       const char *mname, const dyn_trial_result *r, const dyn_ref *ref, const dyn_ref *enc, pl_err *err)
{
    int rc = PL_OK;
    const size_t np = p->t.cycle_points;
    {
        sqlite3_stmt *st = Q(s, DQ_INS_LCYC);
        rc = db_cycle_points(db, np, err);
        if (!rc) {
            sqlite3_bind_int64(st, 1, t->id);
            sqlite3_bind_text(st, 2, mname, -1, SQLITE_STATIC);
            sqlite3_bind_int64(st, 3, (long long)np);
            if (enc ? sqlite3_bind_blob64(st, 4, enc->b[9], (sqlite3_uint64)enc->len[9], SQLITE_STATIC)
                    : db_bind_series_ref(st, 4, r->cyc_load, np * NLOAD, NLOAD, ref->b[9], ref->len[9])) {
                sqlite3_clear_bindings(st);
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding the cycle_load of trial %lld", t->id);
            } else {
                rc = step_done(db, st, "storing cycle_load", err);
            }
        }
    }
    for (int e = 0; e < 4 && !rc; e++) {
        sqlite3_stmt *st = Q(s, DQ_INS_LEV);
        sqlite3_bind_int64(st, 1, t->id);
        sqlite3_bind_text(st, 2, mname, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 3, event_names[e], -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 4, (long long)in->ev_frame[e]);
        sqlite3_bind_double(st, 5, in->ev_pct[e]);
        for (size_t c = 0; c < NLOAD; c++)
            db_bind_real(st, 6 + (int)c, r->ev_load[e][c]);
        rc = step_done(db, st, "storing event_load", err);
    }
    for (size_t c = 0; c < NLOAD && !rc; c++) {
        sqlite3_stmt *st = Q(s, DQ_INS_LPEAK);
        char name[48];
        load_name(c, name, sizeof name);
        sqlite3_bind_int64(st, 1, t->id);
        sqlite3_bind_text(st, 2, mname, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 3, name, -1, SQLITE_TRANSIENT);
        for (int m = 0; m < 2; m++) {
            const double v = r->peak[c][2 * m], f = r->peak[c][2 * m + 1];
            db_bind_real(st, 4 + 3 * m, v);
            if (f >= 0) {
                sqlite3_bind_int64(st, 5 + 3 * m, (long long)f);
                sqlite3_bind_double(st, 6 + 3 * m, dyn_loads_frame_pct(f, in->ev_frame, in->ev_pct));
            }
        }
        rc = step_done(db, st, "storing load_peak", err);
    }
    if (!rc) {
        sqlite3_stmt *st = Q(s, DQ_INS_TLOAD);
        stage_bind_int(st, ":trial_id", t->id);
        stage_bind_text(st, ":model", mname);
        stage_bind_text(st, ":start_event", r->start_event);
        stage_bind_int(st, ":start_frame", r->start_frame);
        stage_bind_int(st, ":end_frame", (long long)in->ev_frame[2]);
        static const char *const what[3] = {"transfer", "generation", "absorption"};
        for (int j = 0; j < 2; j++)
            for (int k = 0; k < 3; k++) {
                char name[48];
                snprintf(name, sizeof name, ":%s_%s_j", joint_names[j], what[k]);
                stage_bind_real(st, name, r->energy[j][k]);
            }
        stage_bind_real(st, ":arm_slot_deg", r->arm_slot);
        stage_bind_int(st, ":frames_skipped", (long long)r->energy_skipped);
        rc = step_done(db, st, "storing trial_load", err);
    }
    return rc;
}

/* Replaces the stored results of one pair; the caller holds the transaction.  enc (NULL:
 * encode here) holds the pair's series as encode_pair made them, a Newton-Euler pair's
 * relative to the Lagrangian BLOBs the caller has just stored in this transaction. */
static int write_result(sqlite3 *db, stage_sql *s, const dyn_params *p, const trial_row *t, const dyn_inputs *in,
                        int model, const char *input_hash, const dyn_trial_result *r, const dyn_ref *enc, pl_err *err)
{
    const char *mname = dyn_trial_model_name(model);
    int rc = PL_OK;
    for (size_t k = 0; k < stage_sql_count(s, DQ_DELETE) && !rc; k++) {
        sqlite3_stmt *del = stage_sql_at(s, DQ_DELETE, k);
        sqlite3_bind_int64(del, 1, t->id);
        sqlite3_bind_text(del, 2, mname, -1, SQLITE_STATIC);
        rc = step_done(db, del, "deleting old dynamics", err);
    }
    dyn_ref ref;
    if (!rc && !enc)
        rc = ref_load(db, t->id, model, &ref, err);
    else
        memset(&ref, 0, sizeof ref);
    sqlite3_stmt *st = Q(s, DQ_INS);
    char now[32];
    db_now(now, sizeof now);
    if (!rc) {
        stage_bind_int(st, ":trial_id", t->id);
        stage_bind_text(st, ":model", mname);
        stage_bind_text(st, ":status", r->failed ? "failed" : "ok");
        stage_bind_text(st, ":reason", r->failed ? r->reason : NULL);
        stage_bind_int(st, ":frames", t->frames);
        stage_bind_text(st, ":kin_input_hash", t->kin_hash);
        stage_bind_text(st, ":input_hash", input_hash);
        stage_bind_text(st, ":param_hash", p->param_hash);
        stage_bind_text(st, ":pitchlab_version", p->version);
        stage_bind_text(st, ":computed_at", now);
        if (!r->failed) {
            const dyn_model_arm_param *a = &r->arm;
            stage_bind_real(st, ":body_mass_kg", a->body_mass);
            stage_bind_text(st, ":body_mass_source", in->mass_source);
            stage_bind_text(st, ":segment_table", p->table);
            stage_bind_real(st, ":mass_trunk_kg", a->frac_trunk * a->body_mass);
            stage_bind_real(st, ":mass_upper_arm_kg", a->frac_upper * a->body_mass);
            stage_bind_real(st, ":mass_forearm_kg", a->frac_fore * a->body_mass);
            stage_bind_real(st, ":mass_hand_kg", a->frac_hand * a->body_mass);
            const double L[8] = {a->trunk_length, a->trunk_radius, a->upper_radius, a->upper_length,
                                 a->fore_length,  a->fore_radius,  a->hand_length,  a->hand_radius};
            for (int k = 0; k < 8; k++) {
                char nm[16];
                snprintf(nm, sizeof nm, ":L%d", k + 1);
                stage_bind_real(st, nm, L[k]);
            }
            stage_bind_text(st, ":radii_source", r->radii_source);
            stage_bind_real(st, ":ghjc_x", a->ghjc[0]);
            stage_bind_real(st, ":ghjc_y", a->ghjc[1]);
            stage_bind_real(st, ":ghjc_z", a->ghjc[2]);
            stage_bind_text(st, ":ghjc_source", in->ghjc_source);
            stage_bind_int(st, ":ball", r->ball);
            stage_bind_real(st, ":ball_mass_kg", r->ball ? a->ball_mass : 0.0);
            if (r->ball_release >= 0)
                stage_bind_int(st, ":ball_release_frame", r->ball_release);
            stage_bind_text(st, ":ball_note", r->ball ? NULL : r->ball_note);
            stage_bind_int(st, ":frames_null", (long long)r->frames_null);
            stage_bind_text(st, ":null_reason", r->frames_null ? r->null_reason : NULL);
            size_t n = in->n;
            static const char *const names[8] = {":net", ":drive", ":muscle_q", ":muscle_length", ":muscle_velocity",
                                                 ":muscle_force", ":loads", ":power"};
            int brc = SQLITE_OK;
            for (int k = 0; enc && k < 8 && !brc; k++)
                brc = sqlite3_bind_blob64(st, sqlite3_bind_parameter_index(st, names[k]), enc->b[k],
                                          (sqlite3_uint64)enc->len[k], SQLITE_STATIC);
            if (!enc)
                brc = bind_f64(st, ":net", r->net, n * NQ, NQ, &ref, 0);
            if (!enc && !brc)
                brc = bind_f64(st, ":drive", r->drive, n * NQ, NQ, &ref, 1);
            if (!enc && !brc)
            {
                size_t w = 0;
                double *packed = pack_muscle_q(r, n, &w);
                brc = packed ? bind_f64(st, ":muscle_q", packed, n * w, w, &ref, 2) : SQLITE_NOMEM;
                free(packed);
            }
            if (!enc && !brc)
                brc = bind_f64(st, ":muscle_length", r->len, n * NM, NM, &ref, 3);
            if (!enc && !brc)
                brc = bind_f64(st, ":muscle_velocity", r->vel, n * NM, NM, &ref, 4);
            if (!enc && !brc)
                brc = bind_f64(st, ":muscle_force", r->force, n * NM, NM, &ref, 5);
            if (!enc && !brc)
                brc = bind_f64(st, ":loads", r->loads, n * NLOAD, NLOAD, &ref, 6);
            if (!enc && !brc)
                brc = bind_f64(st, ":power", r->power, n * NPOW, NPOW, &ref, 7);
            if (brc)
                rc = pl_fail(err, PL_ENOMEM, "out of memory binding the moments of trial %lld", t->id);
            stage_bind_real(st, ":check_max_rel_diff", r->check);
            stage_bind_real(st, ":check_tolerance", p->tol);
        }
        if (rc) {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
        } else {
            rc = step_done(db, st, "storing trial_dynamics", err);
        }
    }
    if (!rc && !r->failed && r->cyc) {
        size_t np = p->t.cycle_points;
        rc = db_cycle_points(db, np, err);
        if (!rc) {
            sqlite3_bind_int64(Q(s, DQ_INS_CYC), 1, t->id);
            sqlite3_bind_text(Q(s, DQ_INS_CYC), 2, mname, -1, SQLITE_STATIC);
            sqlite3_bind_int64(Q(s, DQ_INS_CYC), 3, (long long)np);
            if (enc ? sqlite3_bind_blob64(Q(s, DQ_INS_CYC), 4, enc->b[8], (sqlite3_uint64)enc->len[8], SQLITE_STATIC)
                    : db_bind_series_ref(Q(s, DQ_INS_CYC), 4, r->cyc, np * NCYCCOL, NCYCCOL, ref.b[8], ref.len[8])) {
                sqlite3_clear_bindings(Q(s, DQ_INS_CYC));
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding the cycle_moment of trial %lld", t->id);
            } else {
                rc = step_done(db, Q(s, DQ_INS_CYC), "storing cycle_moment", err);
            }
        }
        for (int e = 0; e < 4 && !rc; e++) {
            sqlite3_bind_int64(Q(s, DQ_INS_EV), 1, t->id);
            sqlite3_bind_text(Q(s, DQ_INS_EV), 2, mname, -1, SQLITE_STATIC);
            sqlite3_bind_text(Q(s, DQ_INS_EV), 3, event_names[e], -1, SQLITE_STATIC);
            sqlite3_bind_int64(Q(s, DQ_INS_EV), 4, (long long)in->ev_frame[e]);
            sqlite3_bind_double(Q(s, DQ_INS_EV), 5, in->ev_pct[e]);
            for (size_t c = 0; c < NCYCCOL; c++)
                db_bind_real(Q(s, DQ_INS_EV), 6 + (int)c, r->ev[e][c]);
            rc = step_done(db, Q(s, DQ_INS_EV), "storing event_moment", err);
        }
        if (!rc)
            rc = write_loads(db, s, p, t, in, mname, r, &ref, enc, err);
    }
    ref_free(&ref);
    return rc;
}

/* ---- the batch ------------------------------------------------------------------------------------ */

/* The hash of what a pair's results depend on.  The anthropometrics enter by value, not by
 * row id: re-importing the same subjects.csv gives new ids and must not force a recompute. */
static void input_hash_of(const dyn_params *p, const trial_row *t, const dyn_inputs *in, int model, char out[33])
{
    char buf[1536];
    int len = snprintf(buf, sizeof buf, "%s|%s|%.17g|%.17g|%.17g|%s|%s", t->kin_hash, dyn_trial_model_name(model), in->mass,
                       in->elbow_width, in->wrist_width, p->param_hash, p->version);
    /* A named set's values enter by value (the default set adds nothing, so hashes of
     * results computed before sets existed stay valid). */
    for (size_t k = 0; k < NM && strcmp(p->muscle_set, "default") && len > 0 && (size_t)len < sizeof buf; k++)
        for (int f = 0; f < 3 && (size_t)len < sizeof buf; f++)
            len += snprintf(buf + len, sizeof buf - (size_t)len, "|%d:%.17g", p->t.set_has[k][f],
                            p->t.set_has[k][f] ? p->t.set_val[k][f] : 0.0);
    hash128_hex(buf, len > 0 ? (size_t)len < sizeof buf ? (size_t)len : sizeof buf - 1 : 0, out);
}

static int read_trials(stage_sql *s, long long only, const shard_spec *shard, trial_row **out, size_t *count,
                       pl_err *err)
{
    *out = NULL;
    *count = 0;
    size_t cap = 0;
    sqlite3_stmt *st = Q(s, DQ_TRIALS);
    sqlite3_bind_int64(st, 1, only);
    sqlite3_bind_int64(st, 2, shard ? shard->n : 0);
    sqlite3_bind_int64(st, 3, shard ? shard->k : 0);
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        if (*count == cap) {
            cap = cap ? 2 * cap : 64;
            trial_row *nt = realloc(*out, cap * sizeof *nt);
            if (!nt) {
                sqlite3_reset(st);
                return pl_fail(err, PL_ENOMEM, "out of memory listing trials");
            }
            *out = nt;
        }
        trial_row *t = &(*out)[(*count)++];
        memset(t, 0, sizeof *t);
        t->id = sqlite3_column_int64(st, 0);
        t->frames = sqlite3_column_int64(st, 1);
        t->rate = sqlite3_column_double(st, 2);
        t->events_ok = !strcmp((const char *)sqlite3_column_text(st, 3), "ok");
        const char *reg = (const char *)sqlite3_column_text(st, 4);
        t->landmark = reg && !strcmp(reg, "landmark");
        const char *dm = (const char *)sqlite3_column_text(st, 20);
        t->spline = dm && !strcmp(dm, "spline");
        t->mirrored = sqlite3_column_int(st, 5) != 0;
        snprintf(t->kin_hash, sizeof t->kin_hash, "%s", (const char *)sqlite3_column_text(st, 6));
        for (int k = 0; k < 8; k++) {
            if (sqlite3_column_type(st, 7 + k) == SQLITE_NULL)
                t->L_null = 1;
            t->L[k] = sqlite3_column_double(st, 7 + k);
        }
        const char *kind = (const char *)sqlite3_column_text(st, 15);
        t->is_pitch = kind && !strcmp(kind, "pitch");
        snprintf(t->dir, sizeof t->dir, "%s", (const char *)sqlite3_column_text(st, 16));
        t->has_pitcher = sqlite3_column_type(st, 18) != SQLITE_NULL;
        t->pitcher_id = sqlite3_column_int64(st, 18);
        const char *code = (const char *)sqlite3_column_text(st, 19);
        snprintf(t->pitcher, sizeof t->pitcher, "%s", code ? code : "?");
    }
    int rc = r == SQLITE_DONE ? PL_OK : db_fail(sqlite3_db_handle(st), "reading the trials", err);
    sqlite3_reset(st);
    return rc;
}

/* One (trial, model) pair to compute: the worker threads fill r. */
typedef struct dyn_task {
    const trial_row *t;
    const dyn_inputs *in;
    int model;
    int bad;                /* the shared inputs already failed: why holds the reason */
    const char *why;
    char hash[33];
    dyn_trial_result r;
    dyn_ref enc;            /* r's series encoded by encode_job, when `encoded` */
    int encoded;
} dyn_task;

static void run_task(const dyn_params *p, dyn_task *k)
{
    if (k->bad) {
        memset(&k->r, 0, sizeof k->r);
        fail(&k->r, "%s", k->why);
    } else if (!no_mass(k->t, k->in, &k->r)) {
        dyn_trial_input li;
        leaf_input(k->t, k->in, &li);
        (void)dyn_trial_compute(&p->t, &li, k->model, &k->r);
    }
}

/* Encodes a computed pair's stored series into k->enc (blob.h), relative to ref's (the
 * Lagrangian pair's encoded BLOBs; NULL for a Lagrangian pair): the bytes write_result would
 * make, as the reference it reads back is the one stored from ref.  Sets k->encoded, or
 * leaves nothing when the pair failed or memory ran out (the writer then encodes). */
static void encode_pair(const dyn_params *p, blob_ctx *cx, dyn_task *k, const dyn_ref *ref)
{
    const dyn_trial_result *r = &k->r;
    memset(&k->enc, 0, sizeof k->enc);
    k->encoded = 0;
    if (r->failed)
        return;
    size_t n = k->in->n, np = p->t.cycle_points, w = 0;
    double *packed = pack_muscle_q(r, n, &w);
    const double *v[NREF] = {r->net, r->drive, packed, r->len, r->vel, r->force, r->loads, r->power, r->cyc,
                             r->cyc ? r->cyc_load : NULL};
    const size_t cols[NREF] = {NQ, NQ, w, NM, NM, NM, NLOAD, NPOW, NCYCCOL, NLOAD};
    const size_t rows[NREF] = {n, n, n, n, n, n, n, n, np, np};
    int ok = packed != NULL;
    for (int i = 0; i < NREF && ok; i++) {
        if (!v[i])
            ok = i >= 8 && !r->cyc; /* only the cycle series are absent, and only without a cycle */
        else if (blob_encode_ref_cx(cx, v[i], rows[i] * cols[i], cols[i], ref ? ref->b[i] : NULL, ref ? ref->len[i] : 0,
                                 &k->enc.b[i], &k->enc.len[i]) != BLOB_OK)
            ok = 0;
    }
    free(packed);
    if (ok)
        k->encoded = 1;
    else
        ref_free(&k->enc), memset(&k->enc, 0, sizeof k->enc);
}

/* One trial in flight: what the calling thread read, and its pairs (at most one per model,
 * the Lagrangian first) as a worker computes and encodes them. */
typedef struct dyn_slot {
    const trial_row *t;
    dyn_inputs in;
    char why[512];
    dyn_task tasks[2];
    size_t ntask;
} dyn_slot;

/* What the pool's jobs share: the parameters, the ring of trials in flight (job seq is
 * slot seq % window) and a codec context per worker. */
typedef struct dyn_ring {
    const dyn_params *p;
    dyn_slot *slots;
    size_t window;
    blob_ctx *const *cx;
} dyn_ring;

/* One trial (base/pool.h job): its pairs computed, then their stored series encoded, the
 * Lagrangian pair first and the Newton-Euler one relative to it, so the writer only stores. */
static int trial_job(void *arg, size_t seq, size_t worker)
{
    const dyn_ring *b = arg;
    dyn_slot *sl = &b->slots[seq % b->window];
    blob_ctx *cx = b->cx[worker];
    dyn_task *k0 = &sl->tasks[0], *k1 = &sl->tasks[1];
    if (sl->ntask == 2 && k0->model == 0 && k1->model == 1 && !k0->bad && !k1->bad && k0->in == k1->in &&
        k0->t == k1->t && !no_mass(k0->t, k0->in, &k0->r)) {
        /* Both models: the Lagrangian pass once per frame for the two (dyn_trial_compute_pair). */
        dyn_trial_input li;
        leaf_input(k0->t, k0->in, &li);
        dyn_trial_result r2[2];
        (void)dyn_trial_compute_pair(&b->p->t, &li, r2);
        k0->r = r2[0];
        k1->r = r2[1];
    } else {
        for (size_t q = 0; q < sl->ntask; q++)
            run_task(b->p, &sl->tasks[q]);
    }
    dyn_task *lag = NULL;
    for (size_t q = 0; q < sl->ntask; q++) {
        dyn_task *k = &sl->tasks[q];
        k->encoded = 0;
        if (k->model == 0) {
            encode_pair(b->p, cx, k, NULL);
            lag = k;
        } else if (lag && lag->encoded) {
            encode_pair(b->p, cx, k, &lag->enc);
        } else if (lag && lag->r.failed) {
            encode_pair(b->p, cx, k, NULL); /* a failed Lagrangian row stores no series: no reference */
        }
    }
    return 0;
}

/* Reads what the models of trial t share into *in (after load_anthro).  Returns 1 with why
 * when the trial cannot be computed for its own data, else 0; database or memory trouble
 * goes to *rc (a pl_code, err filled). */
static int load_inputs(stage_sql *s, blob_ctx *cx, const dyn_params *p, const trial_row *t, dyn_inputs *in, char *why, size_t nwhy,
                       int *rc, pl_err *err)
{
    if (t->frames < 1 || (unsigned long long)t->frames > DYN_MAX_FRAMES) {
        snprintf(why, nwhy, "%lld frames: outside 1..10,000,000", t->frames);
        return 1;
    }
    in->n = (size_t)t->frames;
    if (in->mass <= 0)
        return 0; /* no_mass states the missing mass */
    if (t->L_null) {
        snprintf(why, nwhy, "kinematics hold no segment lengths L1..L8");
        return 1;
    }
    double dir[3] = {0, 0, 0};
    dir[t->dir[1] == 'Y' ? 1 : 0] = t->dir[0] == '-' ? -1.0 : 1.0;
    if (t->mirrored)
        dir[1] = -dir[1];
    if (kin_cardan_heading(dir, in->H)) {
        snprintf(why, nwhy, "throw direction %s gives no heading", t->dir);
        return 1;
    }
    int krc = load_kin(s, cx, p, t, dir, in, why, nwhy);
    if (krc == DYN_READ_FAILED) {
        *rc = db_fail(sqlite3_db_handle(Q(s, DQ_KIN)), "reading kinematics", err);
        return 1;
    }
    if (krc)
        return 1;
    if (load_events(s, t, in) != SQLITE_OK) {
        *rc = db_fail(sqlite3_db_handle(Q(s, DQ_EVENTS)), "reading events", err);
        return 1;
    }
    return 0;
}



/* Counts a stored pair in *S and reports its failure or a flagged check on o->msg. */
static void report_pair(const compute_dyn_options *o, const dyn_params *p, const dyn_task *k, compute_dyn_stats *S)
{
    const dyn_trial_result *r = &k->r;
    const char *mname = dyn_trial_model_name(k->model);
    if (r->failed) {
        S->failed++;
        if (o->msg)
            fprintf(o->msg, "pitchlab: dynamics of trial %lld (%s) failed: %s\n", k->t->id, mname, r->reason);
        return;
    }
    S->computed++;
    S->frames += k->in->n;
    S->frames_null += r->frames_null;
    if (!r->cyc)
        S->no_cycle++;
    if (r->check > S->check_max_rel_diff)
        S->check_max_rel_diff = r->check;
    if (r->check > p->tol) {
        S->check_flagged++;
        if (o->msg)
            fprintf(o->msg, "pitchlab: trial %lld (%s): Lagrange and Newton-Euler differ by %.3g relative "
                    "(tolerance %g)\n", k->t->id, mname, r->check, p->tol);
    }
}

/* *same = 1 when the stored result of task k's pair has k's input hash; *ok = 1 when that
 * result has status 'ok'. */
static int stored_same(stage_sql *s, const dyn_task *k, unsigned char *same, int *ok, pl_err *err)
{
    sqlite3_bind_int64(Q(s, DQ_STORED), 1, k->t->id);
    sqlite3_bind_text(Q(s, DQ_STORED), 2, dyn_trial_model_name(k->model), -1, SQLITE_STATIC);
    int r = sqlite3_step(Q(s, DQ_STORED));
    const char *h = r == SQLITE_ROW ? (const char *)sqlite3_column_text(Q(s, DQ_STORED), 0) : NULL;
    const char *status = r == SQLITE_ROW ? (const char *)sqlite3_column_text(Q(s, DQ_STORED), 1) : NULL;
    *same = h && !strcmp(h, k->hash);
    *ok = status && !strcmp(status, "ok");
    int rc = r == SQLITE_ROW || r == SQLITE_DONE ? PL_OK : db_fail(sqlite3_db_handle(Q(s, DQ_STORED)), "reading stored dynamics", err);
    sqlite3_reset(Q(s, DQ_STORED));
    return rc;
}

int compute_dyn_run(sqlite3 *db, const compute_dyn_options *o, compute_dyn_stats *st, pl_err *err)
{
    compute_dyn_stats zero = {0};
    compute_dyn_stats *S = st ? st : &zero;
    memset(S, 0, sizeof *S);
    if (!db || !o)
        return pl_fail(err, PL_EUSAGE, "compute_dyn_run: NULL database or options");
    int models = o->models ? o->models : COMPUTE_DYN_LAGRANGE;
    if (models & ~(COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON))
        return pl_fail(err, PL_EUSAGE, "unknown model bits 0x%x (lagrange = 1, newton = 2)", (unsigned)models);
    if (o->trial_id < 0)
        return pl_fail(err, PL_EUSAGE, "trial id %lld is not a trial id", o->trial_id);
    if (o->jobs < 0)
        return pl_fail(err, PL_EUSAGE, "jobs must be >= 0, not %d", o->jobs);
    size_t jobs = (size_t)o->jobs;
    if (jobs == 0) {
        long nc = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = nc > 0 ? (size_t)nc : 1;
    }
    if (jobs > DYN_MAX_JOBS)
        jobs = DYN_MAX_JOBS;
    dyn_params p;
    memset(&p, 0, sizeof p);
    int rc = read_params(db, &p, err);
    if (!rc)
        rc = load_muscle_set(db, p.muscle_set, &p, err);
    if (rc)
        return rc;
    stage_sql *s = NULL;
    pool *workers = NULL;
    rc = stage_sql_open(db, dyn_queries, DQ_N, &s, err);
    if (!rc) {
        int prc = pool_open(jobs, DYN_TRIALS_PER_JOB * jobs, 0, &workers);
        if (prc != POOL_OK)
            rc = pl_fail(err, PL_ENOMEM, "cannot start the dynamics threads: %s", pool_strerror(prc));
    }
    /* A codec context per worker for the BLOBs it encodes, and one (the last) for the
     * kinematics this thread decodes. */
    const size_t nthreads = rc ? 0 : pool_threads(workers);
    blob_ctx **cxs = rc ? NULL : calloc(nthreads + 1, sizeof *cxs);
    for (size_t i = 0; cxs && i <= nthreads && !rc; i++)
        if (blob_ctx_open(&cxs[i]) != BLOB_OK)
            rc = pl_fail(err, PL_ENOMEM, "out of memory for the dynamics' codec contexts");
    if (!rc && !cxs)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the dynamics' codec contexts");
    trial_row *trials = NULL;
    size_t nt = 0;
    if (!rc)
        rc = read_trials(s, o->trial_id, &o->shard, &trials, &nt, err);
    if (!rc && o->trial_id > 0 && nt == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "trial %lld has no kinematics with status ok (run the kinematics first)",
                     o->trial_id);
    /* A stream of trials: the calling thread reads trial after trial into a ring of `window`
     * slots and hands each to the workers (its pairs computed and encoded in one job), and
     * stores the oldest finished one whenever the ring is full or the trials have ended, in
     * trial order, one transaction per trial.  Reading, computing and writing overlap, so
     * no core waits for a batch's slowest trial or for the writer. */
    const size_t window = DYN_TRIALS_PER_JOB * jobs; /* the pool's window: at most that many in flight */
    dyn_slot *slots = rc ? NULL : calloc(window, sizeof *slots);
    if (!rc && !slots)
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the dynamics' trials in flight");
    dyn_ring ring = {&p, slots, window, cxs};
    /* The WAL checkpointed every 64 MiB (base/db.h) on a thread of its own, so this thread,
     * the only writer, does not stop for the copying and syncing (base/db_ckpt.h). */
    db_ckpt *ckpt = NULL;
    if (!rc)
        rc = db_ckpt_start(db, DB_BULK_CHECKPOINT_BYTES, &ckpt, err);
    progress pg;
    progress_start(&pg, o->progress ? o->msg : NULL, "dynamics", nt);
    size_t ti = 0, handed = 0, stored = 0;
    int file_checked = 0;
    while (!rc && (ti < nt || stored < handed)) {
        if (ti < nt && pool_room(workers, 0)) {
            /* Reads trial ti into the next slot and hands it in, unless all its pairs are
             * unchanged. */
            const trial_row *t = &trials[ti++];
            dyn_slot *sl = &slots[handed % ring.window];
            memset(sl, 0, sizeof *sl);
            sl->t = t;
            dyn_inputs *in = &sl->in;
            if (load_anthro(s, t, in) != SQLITE_OK) {
                rc = db_fail(db, "reading anthropometrics", err);
                break;
            }
            for (int m = 0; m < 2; m++) {
                if (!(models & (1 << m)))
                    continue;
                S->trials++;
                dyn_task *k = &sl->tasks[sl->ntask];
                memset(k, 0, sizeof *k);
                k->t = t;
                k->in = in;
                k->model = m;
                input_hash_of(&p, t, in, m, k->hash);
                int same = 0;
                if (!o->force) {
                    sqlite3_bind_int64(Q(s, DQ_STORED), 1, t->id);
                    sqlite3_bind_text(Q(s, DQ_STORED), 2, dyn_trial_model_name(m), -1, SQLITE_STATIC);
                    same = sqlite3_step(Q(s, DQ_STORED)) == SQLITE_ROW &&
                           !strcmp((const char *)sqlite3_column_text(Q(s, DQ_STORED), 0), k->hash);
                    sqlite3_reset(Q(s, DQ_STORED));
                }
                if (same)
                    S->unchanged++;
                else
                    sl->ntask++;
            }
            if (sl->ntask == 0) {
                inputs_free(in);
                progress_update(&pg, ti - (handed - stored), 0);
                continue;
            }
            int bad = load_inputs(s, cxs[nthreads], &p, t, in, sl->why, sizeof sl->why, &rc, err);
            for (size_t k = 0; k < sl->ntask; k++) {
                sl->tasks[k].bad = bad;
                sl->tasks[k].why = sl->why;
            }
            if (rc) {
                inputs_free(in);
                break;
            }
            int prc = pool_submit(workers, trial_job, &ring, 0, NULL);
            if (prc != POOL_OK) {
                inputs_free(in);
                rc = pl_fail(err, PL_ENOMEM, "handing a trial to the dynamics threads: %s", pool_strerror(prc));
                break;
            }
            handed++;
            continue;
        }
        size_t seq;
        int status;
        int prc = pool_next(workers, &seq, &status);
        if (prc != POOL_OK) { /* only while trials are pending */
            rc = pl_fail(err, PL_EDATA, "the dynamics threads: %s", pool_strerror(prc));
            break;
        }
        dyn_slot *sl = &slots[seq % ring.window];
        dyn_task *tasks = sl->tasks;
        unsigned char skipped[2] = {0, 0};
        rc = db_begin(db, err);
        int lag_fresh = 0; /* the trial's Lagrangian pair was stored just now, from its task */
        for (size_t q = 0; q < sl->ntask && !rc; q++) {
            /* Another pitchlab may have stored this pair, from the same inputs, since the
             * trial was read: then it is done, once. */
            int was_ok = 0;
            rc = stored_same(s, &tasks[q], &skipped[q], &was_ok, err);
            if (!rc && o->force)
                skipped[q] = 0;
            if (!rc && skipped[q])
                continue;
            /* A failure about to replace a good result may come from a damaged page read
             * as missing input: the file is checked once before anything good is replaced. */
            if (!rc && tasks[q].r.failed && was_ok && !file_checked) {
                file_checked = 1;
                rc = db_quick_check(db, err);
            }
            /* A Newton-Euler pair's BLOBs were encoded against its task's Lagrangian ones:
             * they are used only when those are what this transaction stored. */
            const dyn_task *k = &tasks[q];
            const dyn_ref *enc = k->encoded && (k->model == 0 || lag_fresh) ? &k->enc : NULL;
            if (!rc)
                rc = write_result(db, s, &p, k->t, k->in, k->model, k->hash, &k->r, enc, err);
            if (!rc && k->model == 0)
                lag_fresh = k->encoded || k->r.failed;
        }
        if (!rc)
            rc = db_commit(db, err);
        if (rc && !sqlite3_get_autocommit(db))
            db_rollback(db);
        for (size_t q = 0; q < sl->ntask; q++) {
            if (!rc && skipped[q])
                S->unchanged++;
            else if (!rc)
                report_pair(o, &p, &tasks[q], S);
            dyn_trial_result_free(&tasks[q].r);
            if (tasks[q].encoded)
                ref_free(&tasks[q].enc);
            tasks[q].encoded = 0;
        }
        sl->ntask = 0;
        inputs_free(&sl->in);
        stored++;
        progress_update(&pg, ti - (handed - stored), 0);
        if (!rc)
            rc = db_ckpt_check(ckpt, err); /* a failed checkpoint stops the stage */
    }
    progress_end(&pg);
    int crc = db_ckpt_stop(ckpt, NULL, rc ? NULL : err);
    if (!rc)
        rc = crc;
    /* After a failure the trials still in flight are finished or dropped by the pool, then
     * freed here. */
    pool_close(workers);
    for (size_t i = stored; slots && i < handed; i++) {
        dyn_slot *sl = &slots[i % ring.window];
        for (size_t q = 0; q < sl->ntask; q++) {
            dyn_trial_result_free(&sl->tasks[q].r);
            if (sl->tasks[q].encoded)
                ref_free(&sl->tasks[q].enc);
        }
        inputs_free(&sl->in);
    }
    free(slots);
    free(trials);
    for (size_t i = 0; cxs && i <= nthreads; i++)
        blob_ctx_close(cxs[i]);
    free(cxs);
    stage_sql_close(s);
    if (!rc && S->failed)
        rc = pl_fail(err, PL_EPARTIAL, "dynamics of %zu of %zu trial-model pairs failed", S->failed, S->trials);
    return rc;
}

/* ---- one trial for the explorer ------------------------------------------------------------------- */

void compute_dyn_trial_free(compute_dyn_trial *t)
{
    if (!t)
        return;
    free(t->q);
    free(t->qd);
    free(t->qdd);
    free(t->valid);
    free(t);
}

int compute_dyn_load_trial(sqlite3 *db, long long trial_id, const char *model, const char *muscle_set,
                           compute_dyn_trial **out, pl_err *err)
{
    if (out)
        *out = NULL;
    if (!db || !out || !model)
        return pl_fail(err, PL_EUSAGE, "compute_dyn_load_trial: NULL argument");
    int mi = !strcmp(model, "lagrange") ? 0 : !strcmp(model, "newton") ? 1 : -1;
    if (mi < 0)
        return pl_fail(err, PL_EUSAGE, "unknown model \"%s\" (lagrange or newton)", model);
    if (trial_id < 1)
        return pl_fail(err, PL_EUSAGE, "trial id %lld is not a trial id", trial_id);
    dyn_params p;
    memset(&p, 0, sizeof p);
    int rc = read_params(db, &p, err);
    if (!rc)
        rc = load_muscle_set(db, muscle_set ? muscle_set : p.muscle_set, &p, err);
    if (rc)
        return rc;
    if (p.ghjc_path)
        return pl_fail(err, PL_EUNSUPPORTED, "ghjc_path = 1 moves the arm's base frame by frame; the explorer needs "
                                             "the fixed trial-mean GHJC (pitchlab param set ghjc_path 0)");
    stage_sql *s = NULL;
    trial_row *trials = NULL;
    size_t nt = 0;
    rc = stage_sql_open(db, dyn_queries, DQ_N, &s, err);
    if (!rc)
        rc = read_trials(s, trial_id, NULL, &trials, &nt, err);
    if (!rc && nt == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "trial %lld has no kinematics with status ok (run pitchlab compute first)",
                     trial_id);
    dyn_inputs in;
    memset(&in, 0, sizeof in);
    dyn_trial_result *r = rc ? NULL : calloc(1, sizeof *r);
    compute_dyn_trial *ct = rc ? NULL : calloc(1, sizeof *ct);
    if (!rc && (!r || !ct))
        rc = pl_fail(err, PL_ENOMEM, "out of memory loading trial %lld", trial_id);
    if (!rc) {
        char why[512] = "";
        load_anthro(s, &trials[0], &in);
        if (load_inputs(s, NULL, &p, &trials[0], &in, why, sizeof why, &rc, err) && !rc)
            rc = pl_fail(err, PL_EDATA, "trial %lld: %s", trial_id, why);
        r->ball_release = -1;
        dyn_trial_input li;
        leaf_input(&trials[0], &in, &li);
        if (!rc && (no_mass(&trials[0], &in, r) || dyn_trial_arm(&p.t, &li, mi, r, &ct->model)))
            rc = pl_fail(err, PL_EDATA, "trial %lld: %s", trial_id, r->reason);
    }
    if (!rc) {
        size_t n = in.n;
        ct->trial_id = trial_id;
        ct->nframes = n;
        ct->rate = trials[0].rate;
        ct->arm = r->arm;
        ct->ball_release = r->ball ? r->ball_release : -1;
        ct->have_events = in.have_events;
        memcpy(ct->ev_frame, in.ev_frame, sizeof ct->ev_frame);
        snprintf(ct->muscle_set, sizeof ct->muscle_set, "%s", p.muscle_set);
        memcpy(ct->param_hash, p.param_hash, sizeof ct->param_hash);
        ct->q = in.q;
        ct->qd = in.qd;
        ct->qdd = in.qdd;
        ct->valid = in.valid;
        in.q = in.qd = in.qdd = NULL;
        in.valid = NULL;
        dyn_trial_heading_frames(in.H, n, ct->q, ct->qd, ct->qdd, ct->valid);
        *out = ct;
        ct = NULL;
    }
    inputs_free(&in);
    free(r);
    compute_dyn_trial_free(ct);
    free(trials);
    stage_sql_close(s);
    return rc;
}

/* ---- export ---------------------------------------------------------------------------------------- */

typedef struct export_cols {
    compute_dyn_columns pub;
    const char *ptr[NEXPORT];
    char text[NEXPORT][48];
} export_cols;

void compute_dyn_columns_free(compute_dyn_columns *c)
{
    if (!c)
        return;
    free(c->values);
    free((export_cols *)c);
}

/* Which coordinates each muscle spans depends on the tree alone, so any valid arm tells. */
static int arm_spans(unsigned char spans[NM][DYN_MODEL_MAX_COORDS])
{
    dyn_model_arm_param a;
    memset(&a, 0, sizeof a);
    a.body_mass = 1;
    a.trunk_length = a.trunk_radius = a.upper_length = a.upper_radius = 0.3;
    a.fore_length = a.fore_radius = a.hand_length = a.hand_radius = 0.2;
    a.with_muscles = 1;
    for (size_t k = 0; k < NM; k++) {
        a.muscle[k].insertion[0] = 0.01;
        a.muscle[k].origin[2] = 0.05;
    }
    dyn_model m;
    if (dyn_model_arm_build(&a, &m))
        return -1;
    for (size_t k = 0; k < NM; k++)
        if (dyn_model_muscle_spans(&m, k, spans[k]))
            return -1;
    return 0;
}

int compute_dyn_export_columns(sqlite3 *db, long long trial_id, const char *model, compute_dyn_columns **out,
                               pl_err *err)
{
    if (out)
        *out = NULL;
    if (!db || !out || !model)
        return pl_fail(err, PL_EUSAGE, "compute_dyn_export_columns: NULL argument");
    if (strcmp(model, "lagrange") && strcmp(model, "newton"))
        return pl_fail(err, PL_EUSAGE, "unknown model \"%s\" (lagrange or newton)", model);
    unsigned char spans[NM][DYN_MODEL_MAX_COORDS];
    if (arm_spans(spans))
        return pl_fail(err, PL_EDATA, "the arm model could not be built");
    sqlite3_stmt *st;
    int rc = stage_prepare(db, "sql/queries/dyn_export.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial_id);
    sqlite3_bind_text(st, 2, model, -1, SQLITE_STATIC);
    int r = sqlite3_step(st);
    if (r != SQLITE_ROW) {
        rc = r == SQLITE_DONE ? pl_fail(err, PL_ENOTFOUND, "trial %lld has no stored %s dynamics", trial_id, model)
                              : db_fail(db, "reading stored dynamics", err);
        sqlite3_finalize(st);
        return rc;
    }
    const char *status = (const char *)sqlite3_column_text(st, 0);
    if (!status || strcmp(status, "ok")) {
        const char *why = (const char *)sqlite3_column_text(st, 1);
        rc = pl_fail(err, PL_EDATA, "the %s dynamics of trial %lld failed: %s", model, trial_id, why ? why : "");
        sqlite3_finalize(st);
        return rc;
    }
    long long frames = sqlite3_column_int64(st, 2);
    size_t n = frames > 0 && (unsigned long long)frames <= DYN_MAX_FRAMES ? (size_t)frames : 0;
    /* muscle_q holds, per frame, each muscle's values on the coordinates it spans. */
    size_t w = 0, mcol[NM][NQ];
    for (size_t k = 0; k < NM; k++)
        for (size_t c = 0; c < NQ; c++)
            mcol[k][c] = spans[k][c] ? w++ : (size_t)-1;
    const size_t want[7] = {n * NQ, n * NQ, n * w, n * NM, n * NM, n * NM, n * NLOAD};
    double *b[7] = {0};
    for (int k = 0; k < 7; k++) {
        if (k == 6 && sqlite3_column_type(st, 3 + k) == SQLITE_NULL)
            continue; /* dynamics stored before the loads existed: those columns stay empty */
        int brc = !n || sqlite3_column_type(st, 3 + k) == SQLITE_NULL ? BLOB_E_SIZE
                  : !(b[k] = malloc(want[k] * sizeof *b[k]))          ? BLOB_E_NOMEM
                                                                       : db_column_series_ref(st, 3 + k, 10 + k, want[k], b[k]);
        if (brc) {
            sqlite3_finalize(st);
            for (int f = 0; f <= k; f++)
                free(b[f]);
            return brc == BLOB_E_NOMEM ? pl_fail(err, PL_ENOMEM, "out of memory for the export of trial %lld", trial_id)
                                       : pl_fail(err, PL_EDATA, "the %s dynamics of trial %lld: BLOBs do not hold %lld frames (%s)",
                                                 model, trial_id, frames, blob_strerror(brc));
        }
    }
    export_cols *c = calloc(1, sizeof *c);
    double *v = c ? malloc(n * NEXPORT * sizeof *v) : NULL;
    if (!c || !v) {
        free(c);
        sqlite3_finalize(st);
        for (int k = 0; k < 7; k++)
            free(b[k]);
        return pl_fail(err, PL_ENOMEM, "out of memory for the export of trial %lld", trial_id);
    }
    size_t col = 0;
    for (size_t a = 0; a < NANG; a++)
        snprintf(c->text[col++], sizeof c->text[0], "%s_net_nm", coord_names[3 + a]);
    for (size_t a = 0; a < NANG; a++)
        snprintf(c->text[col++], sizeof c->text[0], "%s_drive_nm", coord_names[3 + a]);
    for (size_t a = 0; a < NANG; a++)
        for (size_t k = 0; k < NM; k++)
            snprintf(c->text[col++], sizeof c->text[0], "%s_%s_nm", coord_names[3 + a], muscle_names[k]);
    for (size_t a = 0; a < 3; a++)
        snprintf(c->text[col++], sizeof c->text[0], "%s_net_n", coord_names[a]);
    for (size_t k = 0; k < NM; k++)
        snprintf(c->text[col++], sizeof c->text[0], "%s_length_m", muscle_names[k]);
    for (size_t k = 0; k < NM; k++)
        snprintf(c->text[col++], sizeof c->text[0], "%s_velocity_mps", muscle_names[k]);
    for (size_t k = 0; k < NM; k++)
        snprintf(c->text[col++], sizeof c->text[0], "%s_force_n", muscle_names[k]);
    for (size_t k = 0; k < NLOAD; k++)
        load_name(k, c->text[col++], sizeof c->text[0]);
    for (size_t k = 0; k < NFIELD; k++)
        snprintf(c->text[col++], sizeof c->text[0], "%s", field_loads[k].name);
    for (size_t k = 0; k < NEXPORT; k++)
        c->ptr[k] = c->text[k];
    for (size_t i = 0; i < n; i++) {
        double *row = &v[i * NEXPORT];
        col = 0;
        for (size_t a = 0; a < NANG; a++)
            row[col++] = b[0][i * NQ + 3 + a];
        for (size_t a = 0; a < NANG; a++)
            row[col++] = b[1][i * NQ + 3 + a];
        for (size_t a = 0; a < NANG; a++)
            for (size_t k = 0; k < NM; k++)
                row[col++] = spans[k][3 + a] ? b[2][i * w + mcol[k][3 + a]] : NAN;
        for (size_t a = 0; a < 3; a++)
            row[col++] = b[0][i * NQ + a];
        for (int s = 0; s < 3; s++)
            for (size_t k = 0; k < NM; k++)
                row[col++] = b[3 + s][i * NM + k];
        const size_t first_load = col;
        for (size_t k = 0; k < NLOAD; k++)
            row[col++] = b[6] ? b[6][i * NLOAD + k] : NAN;
        for (size_t k = 0; k < NFIELD; k++)
            row[col++] = row[first_load + field_loads[k].comp];
    }
    sqlite3_finalize(st);
    for (int k = 0; k < 7; k++)
        free(b[k]);
    c->pub.ncol = NEXPORT;
    c->pub.nframes = n;
    c->pub.names = c->ptr;
    c->pub.values = v;
    *out = &c->pub;
    return PL_OK;
}
