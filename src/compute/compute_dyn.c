/* compute_dyn.c - the dynamics stage (compute_dyn.h; MODEL.md 3-5, 7).
 *
 * The calling thread reads a batch of trials: for each, what every model shares (kinematics
 * BLOBs, events, the GHJC, the pitcher's anthropometrics, trial-mean landmarks from the
 * markers).  Worker threads then compute each (trial, model) pair: build the arm
 * (src/dyn/model.h), run dyn_lagrange_inverse and dyn_newton_inverse on every frame and
 * resolve the Newton-Euler pass into joint loads and powers (src/dyn/loads.h), normalise them
 * to the pitch cycle (src/kin/cycle.h) and reduce the loads to peaks and energies (loads.h).  The calling thread writes each
 * trial's pairs in one transaction.  Everything that can fail for the trial's own data fails
 * before the transaction begins, so a failed pair leaves only its 'failed' row. */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compute/compute_dyn.h"
#include "base/blob.h"
#include "base/db.h"
#include "dyn/lagrange.h"
#include "dyn/loads.h"
#include "dyn/model.h"
#include "dyn/muscle.h"
#include "dyn/newton.h"
#include "base/hash.h"
#include "kin/cardan.h"
#include "kin/cycle.h"
#include "kin/deriv.h"
#include "kin/frames.h"
#include "names.h"
#include "base/progress.h"
#include "base/version.h"

#define NQ DYN_ARM_NCOORD     /* 13 skeletal coordinates, the order of 003_kinematics.sql */
#define NM DYN_ARM_NMUSCLE    /* 5 muscle elements */
#define NCYC 4                /* coordinates of cycle_moment / event_moment */
#define NKIND (2 + NM)        /* net, drive, one per muscle */
#define NCYCCOL (NCYC * NKIND)
#define NANG 10               /* angles of the export: coordinates 3..12 */
#define NLOAD DYN_LOAD_NVAL   /* 36 joint-load components (schema/007_loads.sql) */
#define NPOW DYN_LOAD_NPOWER   /* 6 joint powers */
#define NFIELD 5              /* the field's names of five load components (export) */
#define NEXPORT (NANG * (2 + NM) + 3 + 3 * NM + NLOAD + NFIELD)
#define NDEL 7                /* statements of dyn_delete.sql */
#define DYN_MAX_FRAMES 10000000u
#define DYN_MAX_JOBS 64
#define DYN_TRIALS_PER_JOB 4 /* trials read per worker thread and batch */
#define DYN_CHECKPOINT_PAGES 16384 /* WAL pages between checkpoints (64 MiB at 4 KiB pages) */

static const char *const coord_names[NQ] = {
    "trunk_x",      "trunk_y",       "trunk_z",       "trunk_tilt",       "trunk_lean",
    "trunk_rotation", "gh_abduction", "gh_horizontal_abduction", "gh_rotation", "elbow_flexion",
    "wrist_flexion", "wrist_ulnar_deviation", "wrist_pronation"};
static const char *const muscle_names[NM] = {"biceps", "triceps", "deltoid", "pectoralis_major",
                                             "infraspinatus"};
static const size_t cyc_coord[NCYC] = {DYN_ARM_GH_ABD, DYN_ARM_GH_HABD, DYN_ARM_GH_AXIAL,
                                       DYN_ARM_ELBOW_FLEX};
static const char *const model_names[2] = {"lagrange", "newton"};
static const char *const event_names[4] = {"FC", "MER", "BR", "MIR"};
static const char *const joint_names[DYN_LOAD_NJOINT] = {"shoulder", "elbow", "wrist"};

/* The name of load component k (loads.h order): <joint>_[prox_]<force|moment>_<axis>_<unit>. */
static void load_name(size_t k, char *out, size_t size)
{
    const size_t j = k / DYN_LOAD_NCOMP, c = k % DYN_LOAD_NCOMP;
    const int moment = (c % 6) >= 3;
    snprintf(out, size, "%s_%s%s_%c_%s", joint_names[j], c >= 6 ? "prox_" : "", moment ? "moment" : "force",
             "xyz"[c % 3], moment ? "nm" : "n");
}

/* The field's names for five components (MODEL.md 4b), in export order. */
static const struct { const char *name; size_t comp; } field_loads[NFIELD] = {
    {"elbow_varus_moment_nm", DYN_LOAD_ELBOW * DYN_LOAD_NCOMP + 3},
    {"elbow_compressive_force_n", DYN_LOAD_ELBOW * DYN_LOAD_NCOMP + 2},
    {"shoulder_compressive_force_n", DYN_LOAD_SHOULDER * DYN_LOAD_NCOMP + 2},
    {"shoulder_anterior_force_n", DYN_LOAD_SHOULDER * DYN_LOAD_NCOMP + 0},
    {"shoulder_internal_rotation_moment_nm", DYN_LOAD_SHOULDER * DYN_LOAD_NCOMP + 5},
};

/* ---- parameters ------------------------------------------------------------------------- */

typedef struct dyn_params {
    double gravity;
    char table[16];
    double frac[4];            /* trunk, upper arm, forearm, hand */
    double ball_mass;
    int ball_on[2];            /* per model */
    dyn_muscle_default_in law_in;
    double pcsa[NM], rest[NM];
    double rest_ref;
    double bi_z, tri_z, delt_y, delt_z, pec_x, pec_z, infra_o[3], infra_i[2];
    double tol;
    int ghjc_path;             /* 1: the arm's base follows the stored GHJC path */
    double spline_cutoff_hz;   /* for the path's derivatives under deriv_method spline */
    size_t cycle_points;
    char muscle_set[64];       /* model_param muscle_set, or the caller's override */
    int set_has[NM][3];        /* the set gives K1, K2, mu of this muscle */
    double set_val[NM][3];
    char param_hash[33];
    const char *version;
    double pose_lm[3][3];      /* markerless trials: RSAC, CLAV, RSAA - GHJC in the trunk frame */
} dyn_params;

static int param(sqlite3 *db, const char *name, double *v, pl_err *err)
{
    if (db_param_double(db, name, v, err))
        return pl_fail(err, PL_EDATA, "model parameter %s is missing or not a number", name);
    if (!isfinite(*v))
        return pl_fail(err, PL_EDATA, "model parameter %s is not finite", name);
    return PL_OK;
}

/* The pose_ landmark offsets of 013_poses.sql. */
static int load_pose_params(sqlite3 *db, dyn_params *p, pl_err *err)
{
    static const char *const lm[3] = {"rsac", "clav", "rsaa"};
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 3; c++) {
            char name[48];
            snprintf(name, sizeof name, "pose_%s_%c_m", lm[k], "xyz"[c]);
            int rc = param(db, name, &p->pose_lm[k][c], err);
            if (rc)
                return rc;
        }
    return PL_OK;
}

static int load_params(sqlite3 *db, dyn_params *p, pl_err *err)
{
    double ball_l, ball_n, ghjc_path, points;
    struct { const char *name; double *v; } num[] = {
        {"gravity", &p->gravity},
        {"ball_mass_kg", &p->ball_mass},
        {"ball_mass_lagrange", &ball_l},
        {"ball_mass_newton", &ball_n},
        {"ghjc_path", &ghjc_path},
        {"cycle_points", &points},
        {"muscle_stress_n_per_cm2", &p->law_in.sigma_n_cm2},
        {"muscle_k1_strain", &p->law_in.passive_strain},
        {"muscle_k2_strain", &p->law_in.active_strain},
        {"muscle_vmax_lengths_per_s", &p->law_in.vmax_rest_per_s},
        {"hill_shortening_a", &p->law_in.hill_short},
        {"hill_lengthening_max", &p->law_in.hill_len_max},
        {"hill_lengthening_b", &p->law_in.hill_len},
        {"muscle_rest_reference_upper_arm_m", &p->rest_ref},
        {"muscle_biceps_insertion_z_m", &p->bi_z},
        {"muscle_triceps_insertion_z_m", &p->tri_z},
        {"muscle_deltoid_insertion_y_m", &p->delt_y},
        {"muscle_deltoid_insertion_z_l4", &p->delt_z},
        {"muscle_pectoralis_major_insertion_x_m", &p->pec_x},
        {"muscle_pectoralis_major_insertion_z_l4", &p->pec_z},
        {"muscle_infraspinatus_origin_x_m", &p->infra_o[0]},
        {"muscle_infraspinatus_origin_y_m", &p->infra_o[1]},
        {"muscle_infraspinatus_origin_z_m", &p->infra_o[2]},
        {"muscle_infraspinatus_insertion_x_m", &p->infra_i[0]},
        {"muscle_infraspinatus_insertion_y_m", &p->infra_i[1]},
        {"dyn_check_tolerance", &p->tol},
    };
    for (size_t i = 0; i < sizeof num / sizeof num[0]; i++) {
        int rc = param(db, num[i].name, num[i].v, err);
        if (rc)
            return rc;
    }
    char name[96];
    for (size_t k = 0; k < NM; k++) {
        snprintf(name, sizeof name, "muscle_%s_pcsa_cm2", muscle_names[k]);
        int rc = param(db, name, &p->pcsa[k], err);
        if (!rc) {
            snprintf(name, sizeof name, "muscle_%s_rest_m", muscle_names[k]);
            rc = param(db, name, &p->rest[k], err);
        }
        if (rc)
            return rc;
    }
    if (db_param_text(db, "segment_table", p->table, sizeof p->table, err))
        return pl_fail(err, PL_EDATA, "model parameter segment_table is missing or not text");
    static const char *const bodies[4] = {"trunk", "upper_arm", "forearm", "hand"};
    for (size_t k = 0; k < 4; k++) {
        snprintf(name, sizeof name, "mass_fraction_%s_%s", bodies[k], p->table);
        if (db_param_double(db, name, &p->frac[k], err))
            return pl_fail(err, PL_EDATA, "segment_table \"%s\": no model parameter %s", p->table, name);
        if (!(p->frac[k] >= 0 && p->frac[k] < 1))
            return pl_fail(err, PL_EDATA, "model parameter %s must lie in [0, 1), not %g", name, p->frac[k]);
    }
    if (!(p->gravity >= 0))
        return pl_fail(err, PL_EDATA, "gravity must be >= 0, not %g", p->gravity);
    if (!(p->ball_mass >= 0))
        return pl_fail(err, PL_EDATA, "ball_mass_kg must be >= 0, not %g", p->ball_mass);
    if ((ball_l != 0 && ball_l != 1) || (ball_n != 0 && ball_n != 1))
        return pl_fail(err, PL_EDATA, "ball_mass_lagrange and ball_mass_newton must be 0 or 1");
    p->ball_on[0] = ball_l == 1;
    p->ball_on[1] = ball_n == 1;
    if (ghjc_path != 0 && ghjc_path != 1)
        return pl_fail(err, PL_EDATA, "ghjc_path must be 0 or 1, not %g", ghjc_path);
    p->ghjc_path = ghjc_path == 1;
    if (p->ghjc_path) {
        int rc = param(db, "deriv_spline_cutoff_hz", &p->spline_cutoff_hz, err);
        if (rc)
            return rc;
        if (!db_column_exists(db, "trial_kinematics", "ghjc"))
            return pl_fail(err, PL_EDATA, "ghjc_path = 1 needs the GHJC path of the kinematics (trial_kinematics.ghjc), "
                                          "which this database does not have");
    }
    if (points < 2 || points > 100001 || points != floor(points))
        return pl_fail(err, PL_EDATA, "cycle_points must be a whole number 2..100001, not %g", points);
    p->cycle_points = (size_t)points;
    if (!(p->rest_ref >= 0))
        return pl_fail(err, PL_EDATA, "muscle_rest_reference_upper_arm_m must be >= 0, not %g", p->rest_ref);
    if (!(p->tol > 0))
        return pl_fail(err, PL_EDATA, "dyn_check_tolerance must be positive, not %g", p->tol);
    /* One check of the laws with unit lengths catches every constant that would fail each trial. */
    for (size_t k = 0; k < NM; k++) {
        dyn_muscle_default_in in = p->law_in;
        in.pcsa_cm2 = p->pcsa[k];
        in.rest_length = p->rest[k];
        dyn_muscle_law law;
        int mrc = dyn_muscle_defaults(&in, &law);
        if (mrc)
            return pl_fail(err, PL_EDATA, "muscle %s constants: %s", muscle_names[k], dyn_muscle_strerror(mrc));
    }
    if (db_param_text(db, "muscle_set", p->muscle_set, sizeof p->muscle_set, err))
        snprintf(p->muscle_set, sizeof p->muscle_set, "default");
    int rc = db_param_set_hash(db, p->param_hash, err);
    if (rc)
        return rc;
    p->version = pitchlab_version();
    return PL_OK;
}

/* Reads the constants of the named muscle_param_set into p (nothing for "default").  A set
 * in unknown units (the dissertation's) cannot enter an SI model, so it is refused. */
static int load_muscle_set(sqlite3 *db, const char *set_name, dyn_params *p, pl_err *err)
{
    char name[sizeof p->muscle_set];
    snprintf(name, sizeof name, "%s", set_name);
    memset(p->set_has, 0, sizeof p->set_has);
    snprintf(p->muscle_set, sizeof p->muscle_set, "%s", name);
    if (!strcmp(name, "default"))
        return PL_OK;
    const char *sql = db_query_text("sql/queries/explore_muscle_set.sql");
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/explore_muscle_set.sql");
    sqlite3_stmt *st;
    int rc = db_prepare(db, sql, &st, err);
    if (rc)
        return rc;
    sqlite3_bind_text(st, 1, name, -1, SQLITE_TRANSIENT);
    int found = 0, unknown = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
        found = 1;
        const char *units = (const char *)sqlite3_column_text(st, 0);
        unknown = unknown || !units || strcmp(units, "SI");
        const char *mname = (const char *)sqlite3_column_text(st, 1);
        for (size_t k = 0; mname && k < NM; k++) {
            if (strcmp(mname, muscle_names[k]))
                continue;
            for (int f = 0; f < 3; f++) {
                p->set_has[k][f] = sqlite3_column_type(st, 2 + f) != SQLITE_NULL;
                p->set_val[k][f] = sqlite3_column_double(st, 2 + f);
                if (p->set_has[k][f] && !(p->set_val[k][f] >= 0 && isfinite(p->set_val[k][f])))
                    unknown = 2;
            }
        }
    }
    sqlite3_finalize(st);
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

typedef struct stmts {
    sqlite3_stmt *trials, *anthro, *kin, *markers, *map, *events, *stored, *ins, *ins_cyc, *ins_ev;
    sqlite3_stmt *ins_lcyc, *ins_lev, *ins_lpeak, *ins_tload;
    sqlite3_stmt *ghjc;        /* NULL when trial_kinematics has no GHJC columns */
    sqlite3_stmt *del[NDEL];
    sqlite3_stmt *pose_lm;     /* a markerless trial's stored GHJC mean (013_poses.sql) */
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
    struct { const char *name; sqlite3_stmt **st; } q[] = {
        {"sql/queries/dyn_trials.sql", &s->trials},         {"sql/queries/dyn_anthro.sql", &s->anthro},
        {"sql/queries/dyn_kin.sql", &s->kin},               {"sql/queries/dyn_markers.sql", &s->markers},
        {"sql/queries/dyn_marker_map.sql", &s->map},        {"sql/queries/dyn_events.sql", &s->events},
        {"sql/queries/dyn_stored.sql", &s->stored},         {"sql/queries/dyn_insert.sql", &s->ins},
        {"sql/queries/dyn_insert_cycle.sql", &s->ins_cyc},  {"sql/queries/dyn_insert_event.sql", &s->ins_ev},
        {"sql/queries/dyn_insert_load_cycle.sql", &s->ins_lcyc}, {"sql/queries/dyn_insert_load_event.sql", &s->ins_lev},
        {"sql/queries/dyn_insert_load_peak.sql", &s->ins_lpeak}, {"sql/queries/dyn_insert_trial_load.sql", &s->ins_tload},
        {"sql/queries/dyn_pose_landmarks.sql", &s->pose_lm},
    };
    for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
        int rc = prep(db, q[i].name, q[i].st, err);
        if (rc)
            return rc;
    }
    /* Kinematics written before the GHJC columns existed are read without them. */
    if (db_column_exists(db, "trial_kinematics", "ghjc_trunk_x_m") && db_column_exists(db, "trial_kinematics", "ghjc")) {
        int rc = prep(db, "sql/queries/dyn_kin_ghjc.sql", &s->ghjc, err);
        if (rc)
            return rc;
    }
    const char *tail = db_query_text("sql/queries/dyn_delete.sql");
    if (!tail)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/dyn_delete.sql");
    for (size_t k = 0; k < NDEL; k++) {
        if (sqlite3_prepare_v2(db, tail, -1, &s->del[k], &tail) != SQLITE_OK || !s->del[k])
            return db_fail(db, "sql/queries/dyn_delete.sql", err);
    }
    return PL_OK;
}

static void stmts_close(stmts *s)
{
    sqlite3_stmt *all[] = {s->trials, s->anthro,  s->kin,     s->markers,  s->map,      s->events, s->stored,
                           s->ins,    s->ins_cyc, s->ins_ev,  s->ins_lcyc, s->ins_lev,  s->ins_lpeak, s->ins_tload,
                           s->ghjc,   s->pose_lm};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        sqlite3_finalize(all[i]);
    for (size_t k = 0; k < NDEL; k++)
        sqlite3_finalize(s->del[k]);
}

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
    int rc = prep(db, "sql/queries/dyn_reference.sql", &st, err);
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

static void bind_num(sqlite3_stmt *st, int idx, double v)
{
    if (isfinite(v))
        sqlite3_bind_double(st, idx, v);
    else
        sqlite3_bind_null(st, idx);
}

static void bind_d(sqlite3_stmt *st, const char *name, double v)
{
    bind_num(st, sqlite3_bind_parameter_index(st, name), v);
}

static void bind_i(sqlite3_stmt *st, const char *name, long long v)
{
    sqlite3_bind_int64(st, sqlite3_bind_parameter_index(st, name), v);
}

static void bind_t(sqlite3_stmt *st, const char *name, const char *v)
{
    int idx = sqlite3_bind_parameter_index(st, name);
    if (v)
        sqlite3_bind_text(st, idx, v, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, idx);
}

/* ---- one trial's shared inputs ----------------------------------------------------------------- */

typedef struct dyn_trial {
    long long id, frames, map_id, pitcher_id;
    int has_pitcher, mirrored, is_pitch, events_ok, landmark, spline;
    double rate, L[8];
    int L_null;
    char kin_hash[40], dir[4], pitcher[64];
} dyn_trial;

typedef struct dyn_inputs {
    size_t n;
    double *q, *qd, *qdd;         /* n x 13 */
    unsigned char *valid;         /* n */
    double mass;                  /* 0: none */
    char mass_source[200];
    double elbow_width, wrist_width; /* NaN: not measured */
    double ghjc[3], rsac[3], clav[3], rsaa[3]; /* trial means, trunk frame */
    const char *ghjc_source;      /* "kinematics", "reconstructed" or "path" */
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
static int load_anthro(stmts *s, const dyn_trial *t, dyn_inputs *in)
{
    in->mass = 0;
    in->elbow_width = in->wrist_width = NAN;
    if (!t->has_pitcher)
        return SQLITE_OK;
    sqlite3_stmt *st = s->anthro;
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

static int decode_f64(sqlite3_stmt *st, int col, size_t n, double **out)
{
    if (sqlite3_column_type(st, col) == SQLITE_NULL || !(*out = malloc(n * NQ * sizeof **out)))
        return -1;
    return db_column_series(st, col, n * NQ, *out) == BLOB_OK ? 0 : -1;
}

/* Reads q, qd, qdd and valid.  Returns 0, -1 with why, or DYN_READ_FAILED when SQLite could
 * not read the row (a damaged page is not "missing kinematics"). */
#define DYN_READ_FAILED 2
static int load_kin(stmts *s, const dyn_trial *t, dyn_inputs *in, char *why, size_t nwhy)
{
    sqlite3_stmt *st = s->kin;
    sqlite3_bind_int64(st, 1, t->id);
    int rc = -1;
    int step = sqlite3_step(st);
    if (step != SQLITE_ROW && step != SQLITE_DONE) {
        sqlite3_reset(st);
        return DYN_READ_FAILED;
    }
    if (step == SQLITE_ROW) {
        size_t n = in->n;
        rc = decode_f64(st, 0, n, &in->q);
        if (!rc)
            rc = decode_f64(st, 1, n, &in->qd);
        if (!rc)
            rc = decode_f64(st, 2, n, &in->qdd);
        if (!rc) {
            in->valid = malloc(n ? n : 1);
            if (!in->valid)
                rc = -1;
            else if (sqlite3_column_type(st, 3) == SQLITE_NULL ||
                     blob_decode_u8(sqlite3_column_blob(st, 3), (size_t)sqlite3_column_bytes(st, 3), n, in->valid))
                memset(in->valid, 1, n);
        }
    }
    sqlite3_reset(st);
    if (rc)
        snprintf(why, nwhy, "kinematics BLOBs q, qd, qdd missing or not %lld frames x 13 values", t->frames);
    return rc;
}

enum { LM_C7, LM_T10, LM_CLAV, LM_STRN, LM_RSAA, LM_RSAC, LM_RELB, LM_REMP, LM_N };
static const char *const lm_names[LM_N] = {"C7", "T10", "CLAV", "STRN", "RSAA", "RSAC", "RELB", "REMP"};

static void to_trunk(const kin_frame *T, const double p[3], double out[3])
{
    for (int c = 0; c < 3; c++)
        out[c] = T->R[c] * (p[0] - T->o[0]) + T->R[3 + c] * (p[1] - T->o[1]) + T->R[6 + c] * (p[2] - T->o[2]);
}

/* The trial-mean landmarks in the trunk frame: RSAC, CLAV, RSAA from their markers, the GHJC
 * as EJC + L4 z_h with z_h from the stored GH angles (R_H = R_T Rx(-abd) Ry(hz) Rz(ax), so in
 * T z_h = (sin hz, sin abd cos hz, cos abd cos hz)).  The kinematics fixes z_h = unit(GHJC -
 * EJC) per frame and L4 as the mean of |GHJC - EJC|, so this is the GHJC up to the frame's
 * departure from the mean length.  Returns 0, -1 with why, or a pl_code. */
static int load_landmarks(stmts *s, const dyn_trial *t, dyn_inputs *in, char *why, size_t nwhy, pl_err *err)
{
    size_t n = in->n;
    names_map *map = NULL;
    if (t->map_id) {
        if (names_map_alloc(&map))
            return pl_fail(err, PL_ENOMEM, "out of memory for a marker map");
        sqlite3_bind_int64(s->map, 1, t->map_id);
        while (sqlite3_step(s->map) == SQLITE_ROW) {
            names_error ne;
            if (names_map_set(map, (const char *)sqlite3_column_text(s->map, 0),
                              (const char *)sqlite3_column_text(s->map, 1), &ne)) {
                sqlite3_reset(s->map);
                names_map_free(map);
                snprintf(why, nwhy, "marker map %lld: %.300s", t->map_id, ne.message);
                return -1;
            }
        }
        sqlite3_reset(s->map);
    }
    double *mk[LM_N] = {0};
    int rc = 0;
    sqlite3_stmt *st = s->markers;
    sqlite3_bind_int64(st, 1, t->id);
    while (!rc && sqlite3_step(st) == SQLITE_ROW) {
        const char *label = (const char *)sqlite3_column_text(st, 0);
        const char *model = (const char *)sqlite3_column_text(st, 1);
        if (map) {
            if (names_map_lookup(map, label, t->mirrored ? NAMES_LEFT : NAMES_RIGHT, &model) != NAMES_OK)
                model = NULL;
        } else if (model && t->mirrored) {
            model = names_model_mirror(model);
        }
        int m = -1;
        for (int k = 0; model && k < LM_N; k++)
            if (!strcmp(model, lm_names[k]))
                m = k;
        if (m < 0 || mk[m])
            continue; /* the kinematics stage refuses duplicates; the first is as good here */
        if (db_column_series_count(st, 2, 4) != n * 4)
            continue;
        float *b = malloc((n ? n : 1) * 4 * sizeof *b);
        if (!b || !(mk[m] = malloc(n * 3 * sizeof(double)))) {
            free(b);
            rc = pl_fail(err, PL_ENOMEM, "out of memory for markers");
            break;
        }
        if (db_column_series_f32(st, 2, n * 4, b) != BLOB_OK) {
            free(b);
            free(mk[m]);
            mk[m] = NULL;
            continue;
        }
        for (size_t i = 0; i < n; i++) {
            int missing = b[4 * i + 3] < 0;
            for (size_t k = 0; k < 3; k++)
                mk[m][3 * i + k] = missing ? NAN : b[4 * i + k];
            if (t->mirrored)
                mk[m][3 * i + 1] = -mk[m][3 * i + 1];
        }
        free(b);
    }
    sqlite3_reset(st);
    names_map_free(map);
    char missing[128] = "";
    for (int k = 0; !rc && k < LM_N; k++)
        if (!mk[k]) {
            size_t len = strlen(missing);
            snprintf(missing + len, sizeof missing - len, "%s%s", len ? ", " : "", lm_names[k]);
        }
    if (!rc && missing[0]) {
        snprintf(why, nwhy, "marker(s) %s missing: the trial-mean GHJC and muscle origins need them", missing);
        rc = -1;
    }
    size_t used = 0;
    double sum[4][3] = {{0}};
    for (size_t i = 0; !rc && i < n; i++) {
        const double *q = &in->q[i * NQ];
        if (!in->valid[i] || !isfinite(q[DYN_ARM_GH_ABD]) || !isfinite(q[DYN_ARM_GH_HABD]))
            continue;
        kin_markers km;
        memset(&km, 0, sizeof km);
        int ok = 1;
        for (int k = 0; k < LM_N; k++)
            for (size_t c = 0; c < 3; c++)
                ok = ok && isfinite(mk[k][3 * i + c]);
        if (!ok)
            continue;
        memcpy(km.c7, &mk[LM_C7][3 * i], sizeof km.c7);
        memcpy(km.t10, &mk[LM_T10][3 * i], sizeof km.t10);
        memcpy(km.clav, &mk[LM_CLAV][3 * i], sizeof km.clav);
        memcpy(km.strn, &mk[LM_STRN][3 * i], sizeof km.strn);
        kin_frame T;
        const kin_frames_tol tol = KIN_FRAMES_TOL_DEFAULT;
        if (kin_frames_trunk(&km, &tol, &T))
            continue;
        double ejc[3], v[3];
        for (size_t c = 0; c < 3; c++)
            ejc[c] = 0.5 * (mk[LM_RELB][3 * i + c] + mk[LM_REMP][3 * i + c]);
        to_trunk(&T, ejc, v);
        const double abd = q[DYN_ARM_GH_ABD], hz = q[DYN_ARM_GH_HABD];
        const double zh[3] = {sin(hz), sin(abd) * cos(hz), cos(abd) * cos(hz)};
        for (size_t c = 0; c < 3; c++)
            sum[0][c] += v[c] + t->L[3] * zh[c];
        to_trunk(&T, &mk[LM_RSAC][3 * i], v);
        for (size_t c = 0; c < 3; c++)
            sum[1][c] += v[c];
        to_trunk(&T, &mk[LM_CLAV][3 * i], v);
        for (size_t c = 0; c < 3; c++)
            sum[2][c] += v[c];
        to_trunk(&T, &mk[LM_RSAA][3 * i], v);
        for (size_t c = 0; c < 3; c++)
            sum[3][c] += v[c];
        used++;
    }
    for (int k = 0; k < LM_N; k++)
        free(mk[k]);
    if (rc)
        return rc;
    if (!used) {
        snprintf(why, nwhy, "no frame with valid kinematics and the trunk, shoulder and elbow markers: "
                 "the trial-mean GHJC and muscle origins cannot be placed");
        return -1;
    }
    for (size_t c = 0; c < 3; c++) {
        in->ghjc[c] = sum[0][c] / (double)used;
        in->rsac[c] = sum[1][c] / (double)used;
        in->clav[c] = sum[2][c] / (double)used;
        in->rsaa[c] = sum[3][c] / (double)used;
    }
    return 0;
}

/* A trial whose kinematics came from segment poses (no markers to place the muscle origins):
 * the GHJC is the stored trial mean in T, and RSAC, CLAV and RSAA sit at the model_param
 * offsets pose_<landmark>_<axis>_m from it.  Returns 0, or -1 when the trial is not one. */
static int pose_landmarks(stmts *s, const dyn_params *p, const dyn_trial *t, dyn_inputs *in)
{
    sqlite3_stmt *st = s->pose_lm;
    sqlite3_bind_int64(st, 1, t->id);
    int rc = -1;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL) {
        for (int c = 0; c < 3; c++)
            in->ghjc[c] = sqlite3_column_double(st, c);
        for (int c = 0; c < 3; c++) {
            in->rsac[c] = in->ghjc[c] + p->pose_lm[0][c];
            in->clav[c] = in->ghjc[c] + p->pose_lm[1][c];
            in->rsaa[c] = in->ghjc[c] + p->pose_lm[2][c];
        }
        rc = 0;
    }
    sqlite3_reset(st);
    return rc;
}

/* The GHJC the arm's base uses: the kinematics' stored trial mean in T when it has one (else
 * the reconstruction of load_landmarks stays), and with ghjc_path its stored lab path taken
 * into T frame by frame (R_T from the stored trunk angles and the heading, origin the stored
 * trunk position) with first and second derivatives by the trial's own deriv_method, so the
 * path's rates match how the angles' were made.  Returns 0, or -1 with why. */
static int load_ghjc(stmts *s, const dyn_params *p, const dyn_trial *t, const double dir[3], dyn_inputs *in,
                     char *why, size_t nwhy)
{
    in->ghjc_source = "reconstructed";
    if (!s->ghjc)
        return 0;
    size_t n = in->n;
    sqlite3_stmt *st = s->ghjc;
    sqlite3_bind_int64(st, 1, t->id);
    int rc = 0, have_path = 0;
    if (sqlite3_step(st) == SQLITE_ROW) {
        double g[3];
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            ok = ok && sqlite3_column_type(st, k) != SQLITE_NULL;
            g[k] = sqlite3_column_double(st, k);
            ok = ok && isfinite(g[k]);
        }
        if (ok) {
            memcpy(in->ghjc, g, sizeof g);
            in->ghjc_source = "kinematics";
        }
        double *b = NULL;
        if (p->ghjc_path && sqlite3_column_type(st, 3) != SQLITE_NULL && db_column_series_count(st, 3, 8) == n * 3) {
            have_path = 1;
            in->gpath = malloc(n * 3 * sizeof(double));
            in->gvel = malloc(n * 3 * sizeof(double));
            in->gacc = malloc(n * 3 * sizeof(double));
            b = malloc((n ? n : 1) * 3 * sizeof *b);
            if (!in->gpath || !in->gvel || !in->gacc || !b) {
                snprintf(why, nwhy, "out of memory for the GHJC path");
                rc = -1;
            } else if (db_column_series(st, 3, n * 3, b) != BLOB_OK) {
                snprintf(why, nwhy, "the kinematics' GHJC path does not decode (recompute them)");
                rc = -1;
            }
            for (size_t i = 0; !rc && i < n; i++) {
                const double *q = &in->q[i * NQ];
                double gl[3], R[9];
                for (size_t k = 0; k < 3; k++)
                    gl[k] = b[3 * i + k];
                int fin = isfinite(gl[0]) && isfinite(gl[1]) && isfinite(gl[2]);
                for (size_t k = 0; k < 6; k++)
                    fin = fin && isfinite(q[k]);
                if (!fin || kin_cardan_trunk_matrix(&q[3], dir, R)) {
                    for (size_t k = 0; k < 3; k++)
                        in->gpath[3 * i + k] = NAN;
                    continue;
                }
                for (size_t c = 0; c < 3; c++)
                    in->gpath[3 * i + c] = R[c] * (gl[0] - q[0]) + R[3 + c] * (gl[1] - q[1]) + R[6 + c] * (gl[2] - q[2]);
            }
        }
        free(b);
    }
    sqlite3_reset(st);
    if (rc || !p->ghjc_path)
        return rc;
    if (!have_path) {
        snprintf(why, nwhy, "ghjc_path = 1, but the kinematics hold no GHJC path for this trial (recompute them)");
        return -1;
    }
    if (!(t->rate > 0)) {
        snprintf(why, nwhy, "ghjc_path = 1 needs the point rate to differentiate the GHJC path");
        return -1;
    }
    double *x = malloc(n * sizeof *x), *d1 = malloc(n * sizeof *d1), *d2 = malloc(n * sizeof *d2);
    kin_deriv_ws *ws = NULL;
    double h = 1.0 / t->rate, lambda = 0;
    int drc = !x || !d1 || !d2 ? KIN_DERIV_ENOMEM : 0;
    if (!drc && t->spline && !(drc = kin_deriv_spline_lambda(p->spline_cutoff_hz, t->rate, &lambda)))
        drc = kin_deriv_ws_alloc(&ws, n);
    double sum[3] = {0, 0, 0};
    size_t used = 0;
    for (size_t c = 0; c < 3 && !drc; c++) {
        for (size_t i = 0; i < n; i++)
            x[i] = in->gpath[3 * i + c];
        drc = t->spline ? kin_deriv_smoothing_spline(ws, x, n, h, lambda, NULL, d1, d2)
                        : kin_deriv_central(x, n, h, KIN_DERIV_END_ONE_SIDED, d1, d2);
        for (size_t i = 0; !drc && i < n; i++) {
            in->gvel[3 * i + c] = d1[i];
            in->gacc[3 * i + c] = d2[i];
        }
    }
    for (size_t i = 0; !drc && i < n; i++) {
        const double *g = &in->gpath[3 * i], *v = &in->gvel[3 * i], *a = &in->gacc[3 * i];
        if (!(isfinite(g[0] + g[1] + g[2]) && isfinite(v[0] + v[1] + v[2]) && isfinite(a[0] + a[1] + a[2])))
            continue;
        for (size_t c = 0; c < 3; c++)
            sum[c] += g[c];
        used++;
    }
    kin_deriv_ws_free(ws);
    free(x);
    free(d1);
    free(d2);
    if (drc) {
        snprintf(why, nwhy, "derivatives of the GHJC path: %s", kin_deriv_strerror(drc));
        return -1;
    }
    if (!used) {
        snprintf(why, nwhy, "ghjc_path = 1, but no frame has a GHJC path with its rates");
        return -1;
    }
    for (size_t c = 0; c < 3; c++)
        in->ghjc[c] = sum[c] / (double)used;
    in->ghjc_source = "path";
    return 0;
}

static void load_events(stmts *s, const dyn_trial *t, dyn_inputs *in)
{
    int seen[4] = {0};
    in->fp100 = -1;
    sqlite3_stmt *st = s->events;
    sqlite3_bind_int64(st, 1, t->id);
    while (sqlite3_step(st) == SQLITE_ROW) {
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
}

/* ---- one model's computation -------------------------------------------------------------------- */

typedef struct dyn_result {
    int failed;
    char reason[512];
    dyn_arm_param arm;
    int ball;
    long long ball_release;       /* -1: none */
    char ball_note[160];
    char radii_source[120];
    size_t frames_null;
    char null_reason[300];
    double *net, *drive, *mq, *len, *vel, *force; /* n x 13, n x 13, 5 x n x 13, n x 5 (x3) */
    double check;
    unsigned char spans[NM][DYN_MAX_COORDS];
    double *cyc;                  /* cycle_points x 28, or NULL */
    double ev[4][NCYCCOL];
    double *loads, *power;        /* n x 36, n x 6 (src/dyn/loads.h) */
    double *cyc_load;             /* cycle_points x 36, or NULL */
    double ev_load[4][NLOAD];
    double peak[NLOAD][4];        /* max, its frame, min, its frame (frames as doubles; -1: none) */
    long long start_frame;        /* energies: FP100 or FC .. BR */
    const char *start_event;
    double energy[2][3];          /* shoulder, elbow: transfer, generation, absorption */
    double arm_slot;              /* at BR, degrees */
    size_t energy_skipped;
} dyn_result;

static void result_free(dyn_result *r)
{
    free(r->net);
    free(r->drive);
    free(r->mq);
    free(r->len);
    free(r->vel);
    free(r->force);
    free(r->cyc);
    free(r->loads);
    free(r->power);
    free(r->cyc_load);
}

static int fail(dyn_result *r, const char *fmt, const char *a)
{
    r->failed = 1;
    snprintf(r->reason, sizeof r->reason, fmt, a);
    return -1;
}

/* The value of series `col` (coordinate c of kind k) at frame i, NaN off a muscle's span. */
static double series(const dyn_result *r, size_t n, size_t c, size_t k, size_t i)
{
    if (k == 0)
        return r->net[i * NQ + c];
    if (k == 1)
        return r->drive[i * NQ + c];
    if (!r->spans[k - 2][c])
        return NAN;
    return r->mq[((k - 2) * n + i) * NQ + c];
}

/* Fills r's arm (masses, L1..L8, GHJC, ball, muscle laws with the set's constants,
 * attachments) and builds it into *m with r->spans.  Returns 0, or -1 with r->failed and
 * r->reason when the trial's data cannot give an arm. */
static int arm_of(const dyn_params *p, const dyn_trial *t, const dyn_inputs *in, int model, dyn_result *r,
                  dyn_model *m)
{
    if (in->mass <= 0 && !t->has_pitcher)
        return fail(r, "%s", "trial is not linked to a pitcher (no trials.csv row), so it has no body mass");
    if (in->mass <= 0)
        return fail(r, "pitcher %s has no body mass in anthropometrics (import subjects.csv with a mass "
                       "column): every trial of this pitcher stops here", t->pitcher);
    dyn_arm_param *a = &r->arm;
    a->body_mass = in->mass;
    a->frac_trunk = p->frac[0];
    a->frac_upper = p->frac[1];
    a->frac_fore = p->frac[2];
    a->frac_hand = p->frac[3];
    a->trunk_length = t->L[0];
    a->trunk_radius = t->L[1];
    a->upper_radius = t->L[2];
    a->upper_length = t->L[3];
    a->fore_length = t->L[4];
    a->fore_radius = t->L[5];
    a->hand_length = t->L[6];
    a->hand_radius = t->L[7];
    snprintf(r->radii_source, sizeof r->radii_source, "markers");
    if (isfinite(in->elbow_width) && in->elbow_width > 0)
        a->upper_radius = 0.5 * in->elbow_width;
    if (isfinite(in->wrist_width) && in->wrist_width > 0)
        a->fore_radius = a->hand_radius = 0.5 * in->wrist_width;
    if (isfinite(in->elbow_width) || isfinite(in->wrist_width))
        snprintf(r->radii_source, sizeof r->radii_source, "L3 %s, L6 = L8 %s",
                 isfinite(in->elbow_width) ? "measured elbow width" : "markers",
                 isfinite(in->wrist_width) ? "measured wrist width" : "markers");
    memcpy(a->ghjc, in->ghjc, sizeof a->ghjc);
    a->gravity[2] = -p->gravity;
    a->with_muscles = 1;
    if (!p->ball_on[model]) {
        snprintf(r->ball_note, sizeof r->ball_note, "ball_mass_%s = 0", model_names[model]);
    } else if (!t->is_pitch) {
        snprintf(r->ball_note, sizeof r->ball_note, "not a pitching trial: no ball");
    } else if (!in->have_events) {
        snprintf(r->ball_note, sizeof r->ball_note, "no ball release found: the ball is left out");
    } else {
        r->ball = 1;
        r->ball_release = (long long)in->ev_frame[2];
        a->ball_mass = p->ball_mass;
    }
    const double scale = p->rest_ref > 0 ? t->L[3] / p->rest_ref : 1.0;
    for (size_t k = 0; k < NM; k++) {
        dyn_muscle_default_in li = p->law_in;
        li.pcsa_cm2 = p->pcsa[k];
        li.rest_length = p->rest[k] * scale;
        int mrc = dyn_muscle_defaults(&li, &a->muscle[k].law);
        if (mrc)
            return fail(r, "muscle law: %s", dyn_muscle_strerror(mrc));
        double *const field[3] = {&a->muscle[k].law.k1, &a->muscle[k].law.k2, &a->muscle[k].law.mu};
        for (int f = 0; f < 3; f++)
            if (p->set_has[k][f])
                *field[f] = p->set_val[k][f];
    }
    dyn_arm_landmarks lm = {
        .upper_length = a->upper_length,
        .biceps_insertion = -p->bi_z,
        .triceps_insertion = p->tri_z,
        .deltoid_lateral = -p->delt_y,
        .deltoid_fraction = -p->delt_z,
        .pec_anterior = p->pec_x,
        .pec_fraction = -p->pec_z,
        .infra_insertion = {p->infra_i[0], p->infra_i[1], 0.0},
    };
    memcpy(lm.rsac, in->rsac, sizeof lm.rsac);
    memcpy(lm.clav, in->clav, sizeof lm.clav);
    memcpy(lm.rsaa, in->rsaa, sizeof lm.rsaa);
    memcpy(lm.infra_origin_offset, p->infra_o, sizeof lm.infra_origin_offset);
    int mrc = dyn_arm_attachments(&lm, a);
    if (!mrc)
        mrc = dyn_arm_build(a, m);
    if (mrc)
        return fail(r, "arm model: %s", dyn_model_strerror(mrc));
    for (size_t k = 0; k < NM; k++)
        if (dyn_model_muscle_spans(m, k, r->spans[k]))
            return fail(r, "%s", "arm model: muscle spans");
    return 0;
}

/* The loads' peaks over FC..MIR and the shoulder's and elbow's energies from foot plant
 * (FP100 when found, else FC) to BR (src/dyn/loads.h).  Returns 0, or -1 with r->failed. */
static int load_reductions(const dyn_inputs *in, double rate, dyn_result *r)
{
    const size_t n = in->n, fc = in->ev_frame[0], br = in->ev_frame[2], mir = in->ev_frame[3];
    for (size_t c = 0; c < NLOAD; c++) {
        double mx, mn;
        size_t ax, an;
        if (dyn_loads_peak(r->loads + c, n, NLOAD, fc, mir, &mx, &ax, &mn, &an))
            return fail(r, "%s", "loads: peak window outside the trial");
        r->peak[c][0] = mx;
        r->peak[c][1] = ax == (size_t)-1 ? -1.0 : (double)ax;
        r->peak[c][2] = mn;
        r->peak[c][3] = an == (size_t)-1 ? -1.0 : (double)an;
    }
    r->start_event = "FC";
    r->start_frame = (long long)fc;
    if (in->fp100 >= 0 && (size_t)in->fp100 <= br) {
        r->start_event = "FP100";
        r->start_frame = in->fp100;
    }
    double e[DYN_LOAD_NJOINT][3];
    if (!(rate > 0) || dyn_loads_arm_energy(r->power, n, (size_t)r->start_frame, br, 1.0 / rate, e, &r->energy_skipped))
        return fail(r, "%s", "loads: the energies need a point rate and FC/FP100 before BR");
    memcpy(r->energy, e, sizeof r->energy);
    return 0;
}

/* The arm's lab is the heading frame: trunk translations and their rates as H' p (H is
 * constant), angles unchanged. */
static void to_heading(const double H[9], double *q, double *qd, double *qdd)
{
    double *v3[3] = {q, qd, qdd};
    for (int s = 0; s < 3; s++) {
        double x[3] = {v3[s][0], v3[s][1], v3[s][2]};
        for (int c = 0; c < 3; c++)
            v3[s][c] = H[c] * x[0] + H[3 + c] * x[1] + H[6 + c] * x[2];
    }
}

/* Builds the arm and runs every frame into *r.  Returns 0, or -1 with r->failed and
 * r->reason set when the pair cannot be computed (its data, or memory). */
static int compute_model(const dyn_params *p, const dyn_trial *t, const dyn_inputs *in, int model,
                         dyn_result *r)
{
    size_t n = in->n;
    memset(r, 0, sizeof *r);
    r->ball_release = -1;
    dyn_model m;
    if (arm_of(p, t, in, model, r, &m))
        return -1;
    r->net = malloc(n * NQ * sizeof(double));
    r->drive = malloc(n * NQ * sizeof(double));
    r->mq = malloc(NM * n * NQ * sizeof(double));
    r->len = malloc(n * NM * sizeof(double));
    r->vel = malloc(n * NM * sizeof(double));
    r->force = malloc(n * NM * sizeof(double));
    r->loads = malloc(n * NLOAD * sizeof(double));
    r->power = malloc(n * NPOW * sizeof(double));
    r->arm_slot = NAN;
    if (!r->net || !r->drive || !r->mq || !r->len || !r->vel || !r->force || !r->loads || !r->power) {
        fail(r, "%s", "out of memory for the moments");
        return -1;
    }
    size_t no_kin = 0, no_engine = 0;
    const char *engine_msg = "";
    for (size_t i = 0; i < n; i++) {
        if (r->ball && (long long)i == r->ball_release)
            m.body[DYN_ARM_BALL].mass = 0; /* from ball release on the hand is empty */
        int path_ok = 1;
        if (in->gpath) {
            dyn_body *up = &m.body[DYN_ARM_UPPER];
            memcpy(up->offset, &in->gpath[3 * i], sizeof up->offset);
            memcpy(up->offset_rate, &in->gvel[3 * i], sizeof up->offset_rate);
            memcpy(up->offset_accel, &in->gacc[3 * i], sizeof up->offset_accel);
            for (size_t k = 0; k < 3; k++)
                path_ok = path_ok && isfinite(up->offset[k]) && isfinite(up->offset_rate[k]) &&
                          isfinite(up->offset_accel[k]);
        }
        double q[NQ], qd[NQ], qdd[NQ];
        memcpy(q, &in->q[i * NQ], sizeof q);
        memcpy(qd, &in->qd[i * NQ], sizeof qd);
        memcpy(qdd, &in->qdd[i * NQ], sizeof qdd);
        to_heading(in->H, q, qd, qdd);
        int ok = in->valid[i] != 0 && path_ok;
        for (size_t c = 0; ok && c < NQ; c++)
            ok = isfinite(q[c]) && isfinite(qd[c]) && isfinite(qdd[c]);
        dyn_lagrange_result lr;
        dyn_newton_result nr;
        int erc = 0;
        if (ok) {
            erc = dyn_lagrange_inverse(&m, q, qd, qdd, &lr);
            if (erc)
                engine_msg = dyn_lagrange_strerror(erc);
            else if ((erc = dyn_newton_inverse(&m, q, qd, qdd, &nr)))
                engine_msg = dyn_newton_strerror(erc);
            else if ((erc = dyn_loads_arm(&m, &nr, &r->loads[i * NLOAD], &r->power[i * NPOW])))
                engine_msg = dyn_loads_strerror(erc);
            else if (in->have_events && i == in->ev_frame[2] && dyn_loads_arm_slot(&nr, &r->arm_slot))
                r->arm_slot = NAN;
        }
        if (!ok || erc) {
            if (!ok)
                no_kin++;
            else
                no_engine++;
            for (size_t c = 0; c < NQ; c++)
                r->net[i * NQ + c] = r->drive[i * NQ + c] = NAN;
            for (size_t k = 0; k < NM; k++) {
                for (size_t c = 0; c < NQ; c++)
                    r->mq[(k * n + i) * NQ + c] = NAN;
                r->len[i * NM + k] = r->vel[i * NM + k] = r->force[i * NM + k] = NAN;
            }
            for (size_t k = 0; k < NLOAD; k++)
                r->loads[i * NLOAD + k] = NAN;
            for (size_t k = 0; k < NPOW; k++)
                r->power[i * NPOW + k] = NAN;
            continue;
        }
        const double *own = model == 0 ? lr.net : nr.q, *other = model == 0 ? nr.q : lr.net;
        double big = 0;
        for (size_t c = 0; c < NQ; c++)
            big = fmax(big, fabs(own[c]));
        for (size_t c = 0; c < NQ && big > 0; c++) {
            double rel = fabs(own[c] - other[c]) / fmax(fabs(own[c]), 1e-6 * big);
            if (!(rel <= r->check))
                r->check = rel;
        }
        for (size_t c = 0; c < NQ; c++) {
            double sm = 0;
            for (size_t k = 0; k < NM; k++) {
                r->mq[(k * n + i) * NQ + c] = lr.muscle_q[k][c];
                sm += lr.muscle_q[k][c];
            }
            r->net[i * NQ + c] = own[c];
            r->drive[i * NQ + c] = own[c] - sm;
        }
        for (size_t k = 0; k < NM; k++) {
            r->len[i * NM + k] = lr.length[k];
            r->vel[i * NM + k] = lr.velocity[k];
            r->force[i * NM + k] = lr.force[k];
        }
    }
    r->frames_null = no_kin + no_engine;
    if (no_kin && no_engine)
        snprintf(r->null_reason, sizeof r->null_reason, "%zu frames without kinematics (long marker gaps or invalid "
                 "segment frames); %zu frames the engines refused (%s)", no_kin, no_engine, engine_msg);
    else if (no_kin)
        snprintf(r->null_reason, sizeof r->null_reason, "%zu frames without kinematics (long marker gaps or invalid "
                 "segment frames)", no_kin);
    else if (no_engine)
        snprintf(r->null_reason, sizeof r->null_reason, "%zu frames the engines refused (%s)", no_engine, engine_msg);
    if (!in->have_events)
        return 0;
    size_t np = p->cycle_points;
    r->cyc = malloc(np * NCYCCOL * sizeof(double));
    r->cyc_load = malloc(np * NLOAD * sizeof(double));
    double *x = malloc(n * sizeof *x), *out = malloc(np * sizeof *out);
    if (!r->cyc || !r->cyc_load || !x || !out) {
        free(x);
        free(out);
        fail(r, "%s", "out of memory for the pitch cycle");
        return -1;
    }
    kin_cycle_events ce = {in->ev_frame[0], in->ev_frame[1], in->ev_frame[2], in->ev_frame[3]};
    for (size_t c = 0; c < NCYC && !r->failed; c++)
        for (size_t k = 0; k < NKIND; k++) {
            size_t col = c * NKIND + k;
            for (size_t i = 0; i < n; i++)
                x[i] = series(r, n, cyc_coord[c], k, i);
            for (int e = 0; e < 4; e++)
                r->ev[e][col] = x[in->ev_frame[e]];
            int crc = 0;
            if (k >= 2 && !r->spans[k - 2][cyc_coord[c]]) {
                for (size_t j = 0; j < np; j++)
                    out[j] = NAN;
            } else {
                crc = t->landmark ? kin_cycle_register(x, n, &ce, in->ev_pct[1], in->ev_pct[2], out, np)
                                  : kin_cycle_normalise(x, n, &ce, out, np);
            }
            if (crc) {
                fail(r, "pitch cycle: %s", kin_cycle_strerror(crc));
                break;
            }
            for (size_t j = 0; j < np; j++)
                r->cyc[j * NCYCCOL + col] = out[j];
        }
    for (size_t c = 0; c < NLOAD && !r->failed; c++) {
        for (size_t i = 0; i < n; i++)
            x[i] = r->loads[i * NLOAD + c];
        for (int e = 0; e < 4; e++)
            r->ev_load[e][c] = x[in->ev_frame[e]];
        int crc = t->landmark ? kin_cycle_register(x, n, &ce, in->ev_pct[1], in->ev_pct[2], out, np)
                              : kin_cycle_normalise(x, n, &ce, out, np);
        if (crc) {
            fail(r, "pitch cycle of the loads: %s", kin_cycle_strerror(crc));
            break;
        }
        for (size_t j = 0; j < np; j++)
            r->cyc_load[j * NLOAD + c] = out[j];
    }
    free(x);
    free(out);
    if (r->failed)
        return -1;
    return load_reductions(in, t->rate, r);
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
static double *pack_muscle_q(const dyn_result *r, size_t n, size_t *width)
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
static int write_loads(sqlite3 *db, stmts *s, const dyn_params *p, const dyn_trial *t, const dyn_inputs *in,
                       const char *mname, const dyn_result *r, const dyn_ref *ref, pl_err *err)
{
    int rc = PL_OK;
    const size_t np = p->cycle_points;
    {
        sqlite3_stmt *st = s->ins_lcyc;
        rc = db_cycle_points(db, np, err);
        if (!rc) {
            sqlite3_bind_int64(st, 1, t->id);
            sqlite3_bind_text(st, 2, mname, -1, SQLITE_STATIC);
            sqlite3_bind_int64(st, 3, (long long)np);
            if (db_bind_series_ref(st, 4, r->cyc_load, np * NLOAD, NLOAD, ref->b[9], ref->len[9])) {
                sqlite3_clear_bindings(st);
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding the cycle_load of trial %lld", t->id);
            } else {
                rc = step_done(db, st, "storing cycle_load", err);
            }
        }
    }
    for (int e = 0; e < 4 && !rc; e++) {
        sqlite3_stmt *st = s->ins_lev;
        sqlite3_bind_int64(st, 1, t->id);
        sqlite3_bind_text(st, 2, mname, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 3, event_names[e], -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 4, (long long)in->ev_frame[e]);
        sqlite3_bind_double(st, 5, in->ev_pct[e]);
        for (size_t c = 0; c < NLOAD; c++)
            bind_num(st, 6 + (int)c, r->ev_load[e][c]);
        rc = step_done(db, st, "storing event_load", err);
    }
    for (size_t c = 0; c < NLOAD && !rc; c++) {
        sqlite3_stmt *st = s->ins_lpeak;
        char name[48];
        load_name(c, name, sizeof name);
        sqlite3_bind_int64(st, 1, t->id);
        sqlite3_bind_text(st, 2, mname, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 3, name, -1, SQLITE_TRANSIENT);
        for (int m = 0; m < 2; m++) {
            const double v = r->peak[c][2 * m], f = r->peak[c][2 * m + 1];
            bind_num(st, 4 + 3 * m, v);
            if (f >= 0) {
                sqlite3_bind_int64(st, 5 + 3 * m, (long long)f);
                sqlite3_bind_double(st, 6 + 3 * m, dyn_loads_frame_pct(f, in->ev_frame, in->ev_pct));
            }
        }
        rc = step_done(db, st, "storing load_peak", err);
    }
    if (!rc) {
        sqlite3_stmt *st = s->ins_tload;
        bind_i(st, ":trial_id", t->id);
        bind_t(st, ":model", mname);
        bind_t(st, ":start_event", r->start_event);
        bind_i(st, ":start_frame", r->start_frame);
        bind_i(st, ":end_frame", (long long)in->ev_frame[2]);
        static const char *const what[3] = {"transfer", "generation", "absorption"};
        for (int j = 0; j < 2; j++)
            for (int k = 0; k < 3; k++) {
                char name[48];
                snprintf(name, sizeof name, ":%s_%s_j", joint_names[j], what[k]);
                bind_d(st, name, r->energy[j][k]);
            }
        bind_d(st, ":arm_slot_deg", r->arm_slot);
        bind_i(st, ":frames_skipped", (long long)r->energy_skipped);
        rc = step_done(db, st, "storing trial_load", err);
    }
    return rc;
}

/* Replaces the stored results of one pair; the caller holds the transaction. */
static int write_result(sqlite3 *db, stmts *s, const dyn_params *p, const dyn_trial *t, const dyn_inputs *in,
                        int model, const char *input_hash, const dyn_result *r, pl_err *err)
{
    const char *mname = model_names[model];
    int rc = PL_OK;
    for (size_t k = 0; k < NDEL && !rc; k++) {
        sqlite3_bind_int64(s->del[k], 1, t->id);
        sqlite3_bind_text(s->del[k], 2, mname, -1, SQLITE_STATIC);
        rc = step_done(db, s->del[k], "deleting old dynamics", err);
    }
    dyn_ref ref;
    if (!rc)
        rc = ref_load(db, t->id, model, &ref, err);
    else
        memset(&ref, 0, sizeof ref);
    sqlite3_stmt *st = s->ins;
    char now[32];
    db_now(now, sizeof now);
    if (!rc) {
        bind_i(st, ":trial_id", t->id);
        bind_t(st, ":model", mname);
        bind_t(st, ":status", r->failed ? "failed" : "ok");
        bind_t(st, ":reason", r->failed ? r->reason : NULL);
        bind_i(st, ":frames", t->frames);
        bind_t(st, ":kin_input_hash", t->kin_hash);
        bind_t(st, ":input_hash", input_hash);
        bind_t(st, ":param_hash", p->param_hash);
        bind_t(st, ":pitchlab_version", p->version);
        bind_t(st, ":computed_at", now);
        if (!r->failed) {
            const dyn_arm_param *a = &r->arm;
            bind_d(st, ":body_mass_kg", a->body_mass);
            bind_t(st, ":body_mass_source", in->mass_source);
            bind_t(st, ":segment_table", p->table);
            bind_d(st, ":mass_trunk_kg", a->frac_trunk * a->body_mass);
            bind_d(st, ":mass_upper_arm_kg", a->frac_upper * a->body_mass);
            bind_d(st, ":mass_forearm_kg", a->frac_fore * a->body_mass);
            bind_d(st, ":mass_hand_kg", a->frac_hand * a->body_mass);
            const double L[8] = {a->trunk_length, a->trunk_radius, a->upper_radius, a->upper_length,
                                 a->fore_length,  a->fore_radius,  a->hand_length,  a->hand_radius};
            for (int k = 0; k < 8; k++) {
                char nm[16];
                snprintf(nm, sizeof nm, ":L%d", k + 1);
                bind_d(st, nm, L[k]);
            }
            bind_t(st, ":radii_source", r->radii_source);
            bind_d(st, ":ghjc_x", a->ghjc[0]);
            bind_d(st, ":ghjc_y", a->ghjc[1]);
            bind_d(st, ":ghjc_z", a->ghjc[2]);
            bind_t(st, ":ghjc_source", in->ghjc_source);
            bind_i(st, ":ball", r->ball);
            bind_d(st, ":ball_mass_kg", r->ball ? a->ball_mass : 0.0);
            if (r->ball_release >= 0)
                bind_i(st, ":ball_release_frame", r->ball_release);
            bind_t(st, ":ball_note", r->ball ? NULL : r->ball_note);
            bind_i(st, ":frames_null", (long long)r->frames_null);
            bind_t(st, ":null_reason", r->frames_null ? r->null_reason : NULL);
            size_t n = in->n;
            int brc = bind_f64(st, ":net", r->net, n * NQ, NQ, &ref, 0);
            if (!brc)
                brc = bind_f64(st, ":drive", r->drive, n * NQ, NQ, &ref, 1);
            if (!brc)
            {
                size_t w = 0;
                double *packed = pack_muscle_q(r, n, &w);
                brc = packed ? bind_f64(st, ":muscle_q", packed, n * w, w, &ref, 2) : SQLITE_NOMEM;
                free(packed);
            }
            if (!brc)
                brc = bind_f64(st, ":muscle_length", r->len, n * NM, NM, &ref, 3);
            if (!brc)
                brc = bind_f64(st, ":muscle_velocity", r->vel, n * NM, NM, &ref, 4);
            if (!brc)
                brc = bind_f64(st, ":muscle_force", r->force, n * NM, NM, &ref, 5);
            if (!brc)
                brc = bind_f64(st, ":loads", r->loads, n * NLOAD, NLOAD, &ref, 6);
            if (!brc)
                brc = bind_f64(st, ":power", r->power, n * NPOW, NPOW, &ref, 7);
            if (brc)
                rc = pl_fail(err, PL_ENOMEM, "out of memory binding the moments of trial %lld", t->id);
            bind_d(st, ":check_max_rel_diff", r->check);
            bind_d(st, ":check_tolerance", p->tol);
        }
        if (rc) {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
        } else {
            rc = step_done(db, st, "storing trial_dynamics", err);
        }
    }
    if (!rc && !r->failed && r->cyc) {
        size_t np = p->cycle_points;
        rc = db_cycle_points(db, np, err);
        if (!rc) {
            sqlite3_bind_int64(s->ins_cyc, 1, t->id);
            sqlite3_bind_text(s->ins_cyc, 2, mname, -1, SQLITE_STATIC);
            sqlite3_bind_int64(s->ins_cyc, 3, (long long)np);
            if (db_bind_series_ref(s->ins_cyc, 4, r->cyc, np * NCYCCOL, NCYCCOL, ref.b[8], ref.len[8])) {
                sqlite3_clear_bindings(s->ins_cyc);
                rc = pl_fail(err, PL_ENOMEM, "out of memory encoding the cycle_moment of trial %lld", t->id);
            } else {
                rc = step_done(db, s->ins_cyc, "storing cycle_moment", err);
            }
        }
        for (int e = 0; e < 4 && !rc; e++) {
            sqlite3_bind_int64(s->ins_ev, 1, t->id);
            sqlite3_bind_text(s->ins_ev, 2, mname, -1, SQLITE_STATIC);
            sqlite3_bind_text(s->ins_ev, 3, event_names[e], -1, SQLITE_STATIC);
            sqlite3_bind_int64(s->ins_ev, 4, (long long)in->ev_frame[e]);
            sqlite3_bind_double(s->ins_ev, 5, in->ev_pct[e]);
            for (size_t c = 0; c < NCYCCOL; c++)
                bind_num(s->ins_ev, 6 + (int)c, r->ev[e][c]);
            rc = step_done(db, s->ins_ev, "storing event_moment", err);
        }
        if (!rc)
            rc = write_loads(db, s, p, t, in, mname, r, &ref, err);
    }
    ref_free(&ref);
    return rc;
}

/* ---- the batch ------------------------------------------------------------------------------------ */

/* The hash of what a pair's results depend on.  The anthropometrics enter by value, not by
 * row id: re-importing the same subjects.csv gives new ids and must not force a recompute. */
static void input_hash_of(const dyn_params *p, const dyn_trial *t, const dyn_inputs *in, int model, char out[33])
{
    char buf[1536];
    int len = snprintf(buf, sizeof buf, "%s|%s|%.17g|%.17g|%.17g|%s|%s", t->kin_hash, model_names[model], in->mass,
                       in->elbow_width, in->wrist_width, p->param_hash, p->version);
    /* A named set's values enter by value (the default set adds nothing, so hashes of
     * results computed before sets existed stay valid). */
    for (size_t k = 0; k < NM && strcmp(p->muscle_set, "default") && len > 0 && (size_t)len < sizeof buf; k++)
        for (int f = 0; f < 3 && (size_t)len < sizeof buf; f++)
            len += snprintf(buf + len, sizeof buf - (size_t)len, "|%d:%.17g", p->set_has[k][f],
                            p->set_has[k][f] ? p->set_val[k][f] : 0.0);
    hash128_hex(buf, len > 0 ? (size_t)len < sizeof buf ? (size_t)len : sizeof buf - 1 : 0, out);
}

static int read_trials(stmts *s, long long only, const shard_spec *shard, dyn_trial **out, size_t *count,
                       pl_err *err)
{
    *out = NULL;
    *count = 0;
    size_t cap = 0;
    sqlite3_stmt *st = s->trials;
    sqlite3_bind_int64(st, 1, only);
    sqlite3_bind_int64(st, 2, shard ? shard->n : 0);
    sqlite3_bind_int64(st, 3, shard ? shard->k : 0);
    int r;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        if (*count == cap) {
            cap = cap ? 2 * cap : 64;
            dyn_trial *nt = realloc(*out, cap * sizeof *nt);
            if (!nt) {
                sqlite3_reset(st);
                return pl_fail(err, PL_ENOMEM, "out of memory listing trials");
            }
            *out = nt;
        }
        dyn_trial *t = &(*out)[(*count)++];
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
        t->map_id = sqlite3_column_int64(st, 17);
        t->has_pitcher = sqlite3_column_type(st, 18) != SQLITE_NULL;
        t->pitcher_id = sqlite3_column_int64(st, 18);
        const char *code = (const char *)sqlite3_column_text(st, 19);
        snprintf(t->pitcher, sizeof t->pitcher, "%s", code ? code : "?");
    }
    sqlite3_reset(st);
    return PL_OK;
}

/* One (trial, model) pair to compute: the worker threads fill r. */
typedef struct dyn_task {
    const dyn_trial *t;
    const dyn_inputs *in;
    int model;
    int bad;                /* the shared inputs already failed: why holds the reason */
    const char *why;
    char hash[33];
    dyn_result r;
} dyn_task;

typedef struct dyn_pool {
    const dyn_params *p;
    dyn_task *tasks;
    size_t ntask, next;
    pthread_mutex_t lock;
} dyn_pool;

static void run_task(const dyn_params *p, dyn_task *k)
{
    if (k->bad) {
        memset(&k->r, 0, sizeof k->r);
        fail(&k->r, "%s", k->why);
    } else if (compute_model(p, k->t, k->in, k->model, &k->r) && !k->r.failed) {
        k->r.failed = 1;
    }
}

static void *worker(void *arg)
{
    dyn_pool *pool = arg;
    for (;;) {
        pthread_mutex_lock(&pool->lock);
        size_t i = pool->next < pool->ntask ? pool->next++ : pool->ntask;
        pthread_mutex_unlock(&pool->lock);
        if (i == pool->ntask)
            return NULL;
        run_task(pool->p, &pool->tasks[i]);
    }
}

/* Computes every task, on up to `jobs` threads (the calling thread alone when threads
 * cannot be started). */
static void run_tasks(const dyn_params *p, dyn_task *tasks, size_t ntask, size_t jobs)
{
    dyn_pool pool = {.p = p, .tasks = tasks, .ntask = ntask, .next = 0};
    pthread_t th[DYN_MAX_JOBS];
    size_t started = 0;
    if (jobs > 1 && ntask > 1 && pthread_mutex_init(&pool.lock, NULL) == 0) {
        size_t want = jobs < ntask ? jobs : ntask;
        while (started < want && pthread_create(&th[started], NULL, worker, &pool) == 0)
            started++;
        for (size_t k = 0; k < started; k++)
            pthread_join(th[k], NULL);
        pthread_mutex_destroy(&pool.lock);
    }
    for (size_t i = pool.next; i < ntask; i++) /* everything when no thread ran */
        run_task(p, &tasks[i]);
}

/* Reads what the models of trial t share into *in (after load_anthro).  Returns 1 with why
 * when the trial cannot be computed for its own data, else 0; database or memory trouble
 * goes to *rc (a pl_code, err filled). */
static int load_inputs(stmts *s, const dyn_params *p, const dyn_trial *t, dyn_inputs *in, char *why, size_t nwhy,
                       int *rc, pl_err *err)
{
    if (t->frames < 1 || (unsigned long long)t->frames > DYN_MAX_FRAMES) {
        snprintf(why, nwhy, "%lld frames: outside 1..10,000,000", t->frames);
        return 1;
    }
    in->n = (size_t)t->frames;
    if (in->mass <= 0)
        return 0; /* compute_model states the missing mass */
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
    int krc = load_kin(s, t, in, why, nwhy);
    if (krc == DYN_READ_FAILED) {
        *rc = db_fail(sqlite3_db_handle(s->kin), "reading kinematics", err);
        return 1;
    }
    if (krc)
        return 1;
    int lrc = load_landmarks(s, t, in, why, nwhy, err);
    if (lrc < 0 && pose_landmarks(s, p, t, in) == 0)
        lrc = 0; /* a markerless trial: its landmarks come from the GHJC and the pose_ offsets */
    if (lrc > 0) {
        *rc = lrc;
        return 1;
    }
    if (lrc < 0)
        return 1;
    if (load_ghjc(s, p, t, dir, in, why, nwhy))
        return 1;
    load_events(s, t, in);
    return 0;
}

/* Counts a stored pair in *S and reports its failure or a flagged check on o->msg. */
static void report_pair(const compute_dyn_options *o, const dyn_params *p, const dyn_task *k, compute_dyn_stats *S)
{
    const dyn_result *r = &k->r;
    const char *mname = model_names[k->model];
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
static int stored_same(stmts *s, const dyn_task *k, unsigned char *same, int *ok, pl_err *err)
{
    sqlite3_bind_int64(s->stored, 1, k->t->id);
    sqlite3_bind_text(s->stored, 2, model_names[k->model], -1, SQLITE_STATIC);
    int r = sqlite3_step(s->stored);
    const char *h = r == SQLITE_ROW ? (const char *)sqlite3_column_text(s->stored, 0) : NULL;
    const char *status = r == SQLITE_ROW ? (const char *)sqlite3_column_text(s->stored, 1) : NULL;
    *same = h && !strcmp(h, k->hash);
    *ok = status && !strcmp(status, "ok");
    int rc = r == SQLITE_ROW || r == SQLITE_DONE ? PL_OK : db_fail(sqlite3_db_handle(s->stored), "reading stored dynamics", err);
    sqlite3_reset(s->stored);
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
    int rc = load_params(db, &p, err);
    if (!rc)
        rc = load_pose_params(db, &p, err);
    if (!rc)
        rc = load_muscle_set(db, p.muscle_set, &p, err);
    if (rc)
        return rc;
    stmts s;
    rc = stmts_open(db, &s, err);
    dyn_trial *trials = NULL;
    size_t nt = 0;
    if (!rc)
        rc = read_trials(&s, o->trial_id, &o->shard, &trials, &nt, err);
    if (!rc && o->trial_id > 0 && nt == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "trial %lld has no kinematics with status ok (run the kinematics first)",
                     o->trial_id);
    /* Batches of a few trials per thread: the calling thread reads a batch, the workers
     * compute it, the calling thread writes it in trial order. */
    const size_t batch = DYN_TRIALS_PER_JOB * jobs;
    dyn_inputs *ins = rc ? NULL : calloc(batch, sizeof *ins);
    char (*whys)[512] = rc ? NULL : calloc(batch, sizeof *whys);
    dyn_task *tasks = rc ? NULL : calloc(2 * batch, sizeof *tasks);
    unsigned char *skipped = rc ? NULL : calloc(2 * batch, 1);
    if (!rc && (!ins || !whys || !tasks || !skipped))
        rc = pl_fail(err, PL_ENOMEM, "out of memory for the dynamics batch");
    /* As the importer and the kinematics do: a trial writes some 100 pages, and each
     * checkpoint syncs, so checkpoint every DYN_CHECKPOINT_PAGES rather than every 1,000. */
    sqlite3_wal_autocheckpoint(db, DYN_CHECKPOINT_PAGES);
    progress pg;
    progress_start(&pg, o->progress ? o->msg : NULL, "dynamics", nt);
    size_t ti = 0;
    int file_checked = 0;
    while (ti < nt && !rc) {
        size_t nin = 0, ntask = 0;
        for (; ti < nt && nin < batch && !rc; ti++) {
            const dyn_trial *t = &trials[ti];
            dyn_inputs *in = &ins[nin];
            memset(in, 0, sizeof *in);
            if (load_anthro(&s, t, in) != SQLITE_OK) {
                rc = db_fail(db, "reading anthropometrics", err);
                break;
            }
            size_t first = ntask;
            for (int m = 0; m < 2; m++) {
                if (!(models & (1 << m)))
                    continue;
                S->trials++;
                dyn_task *k = &tasks[ntask];
                memset(k, 0, sizeof *k);
                k->t = t;
                k->in = in;
                k->model = m;
                input_hash_of(&p, t, in, m, k->hash);
                int same = 0;
                if (!o->force) {
                    sqlite3_bind_int64(s.stored, 1, t->id);
                    sqlite3_bind_text(s.stored, 2, model_names[m], -1, SQLITE_STATIC);
                    same = sqlite3_step(s.stored) == SQLITE_ROW &&
                           !strcmp((const char *)sqlite3_column_text(s.stored, 0), k->hash);
                    sqlite3_reset(s.stored);
                }
                if (same)
                    S->unchanged++;
                else
                    ntask++;
            }
            if (ntask == first) {
                inputs_free(in);
                continue;
            }
            whys[nin][0] = '\0';
            int bad = load_inputs(&s, &p, t, in, whys[nin], sizeof whys[nin], &rc, err);
            for (size_t k = first; k < ntask; k++) {
                tasks[k].bad = bad;
                tasks[k].why = whys[nin];
            }
            nin++;
        }
        if (!rc)
            run_tasks(&p, tasks, ntask, jobs);
        for (size_t i = 0; i < ntask;) {
            /* One transaction per trial: its models' pairs are consecutive tasks. */
            size_t j = i;
            while (j < ntask && tasks[j].t == tasks[i].t)
                j++;
            if (!rc)
                rc = db_begin(db, err);
            for (size_t q = i; q < j && !rc; q++) {
                /* Another pitchlab may have stored this pair, from the same inputs, since the
                 * batch was read: then it is done, once. */
                skipped[q] = 0;
                int was_ok = 0;
                rc = stored_same(&s, &tasks[q], &skipped[q], &was_ok, err);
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
                if (!rc)
                    rc = write_result(db, &s, &p, tasks[q].t, tasks[q].in, tasks[q].model, tasks[q].hash,
                                      &tasks[q].r, err);
            }
            if (!rc)
                rc = db_commit(db, err);
            if (rc && !sqlite3_get_autocommit(db))
                db_rollback(db);
            for (size_t q = i; q < j; q++) {
                if (!rc && skipped[q])
                    S->unchanged++;
                else if (!rc)
                    report_pair(o, &p, &tasks[q], S);
                result_free(&tasks[q].r);
            }
            i = j;
        }
        for (size_t i = 0; i < nin; i++)
            inputs_free(&ins[i]);
        progress_update(&pg, ti, 0);
    }
    progress_end(&pg);
    sqlite3_wal_autocheckpoint(db, 1000);
    free(ins);
    free(whys);
    free(tasks);
    free(skipped);
    free(trials);
    stmts_close(&s);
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
    int rc = load_params(db, &p, err);
    if (!rc)
        rc = load_pose_params(db, &p, err);
    if (!rc)
        rc = load_muscle_set(db, muscle_set ? muscle_set : p.muscle_set, &p, err);
    if (rc)
        return rc;
    if (p.ghjc_path)
        return pl_fail(err, PL_EUNSUPPORTED, "ghjc_path = 1 moves the arm's base frame by frame; the explorer needs "
                                             "the fixed trial-mean GHJC (pitchlab param set ghjc_path 0)");
    stmts s;
    dyn_trial *trials = NULL;
    size_t nt = 0;
    rc = stmts_open(db, &s, err);
    if (!rc)
        rc = read_trials(&s, trial_id, NULL, &trials, &nt, err);
    if (!rc && nt == 0)
        rc = pl_fail(err, PL_ENOTFOUND, "trial %lld has no kinematics with status ok (run pitchlab compute first)",
                     trial_id);
    dyn_inputs in;
    memset(&in, 0, sizeof in);
    dyn_result *r = rc ? NULL : calloc(1, sizeof *r);
    compute_dyn_trial *ct = rc ? NULL : calloc(1, sizeof *ct);
    if (!rc && (!r || !ct))
        rc = pl_fail(err, PL_ENOMEM, "out of memory loading trial %lld", trial_id);
    if (!rc) {
        char why[512] = "";
        load_anthro(&s, &trials[0], &in);
        if (load_inputs(&s, &p, &trials[0], &in, why, sizeof why, &rc, err) && !rc)
            rc = pl_fail(err, PL_EDATA, "trial %lld: %s", trial_id, why);
        r->ball_release = -1;
        if (!rc && arm_of(&p, &trials[0], &in, mi, r, &ct->model))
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
        for (size_t i = 0; i < n; i++) {
            double *q = &ct->q[i * NQ], *qd = &ct->qd[i * NQ], *qdd = &ct->qdd[i * NQ];
            to_heading(in.H, q, qd, qdd);
            int ok = ct->valid[i] != 0;
            for (size_t c = 0; ok && c < NQ; c++)
                ok = isfinite(q[c]) && isfinite(qd[c]) && isfinite(qdd[c]);
            ct->valid[i] = (unsigned char)ok;
        }
        *out = ct;
        ct = NULL;
    }
    inputs_free(&in);
    free(r);
    compute_dyn_trial_free(ct);
    free(trials);
    stmts_close(&s);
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
static int arm_spans(unsigned char spans[NM][DYN_MAX_COORDS])
{
    dyn_arm_param a;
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
    if (dyn_arm_build(&a, &m))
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
    unsigned char spans[NM][DYN_MAX_COORDS];
    if (arm_spans(spans))
        return pl_fail(err, PL_EDATA, "the arm model could not be built");
    sqlite3_stmt *st;
    int rc = prep(db, "sql/queries/dyn_export.sql", &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial_id);
    sqlite3_bind_text(st, 2, model, -1, SQLITE_STATIC);
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOTFOUND, "trial %lld has no stored %s dynamics", trial_id, model);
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
