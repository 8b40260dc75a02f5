/* ingest_write.c - the single writer of the import: one trial_rec, one transaction
 * (ingest_int.h).  A failure anywhere rolls the whole trial back, so the database never
 * holds half a trial; SQLite's journal gives the same guarantee when the process is killed. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/db.h"
#include "ingest/ingest_int.h"
#include "base/version.h"

int ingest_writer_open(sqlite3 *db, ingest_writer *w, pl_err *err)
{
    memset(w, 0, sizeof *w);
    w->db = db;
    snprintf(w->version, sizeof w->version, "%s", pitchlab_version());
    struct {
        sqlite3_stmt **st;
        const char *sql;
    } s[] = {
        {&w->del_trial, "DELETE FROM trial WHERE id = ?1"},
        {&w->ins_trial,
         "INSERT INTO trial(path, content_hash, bytes, point_rate, analog_rate, frames, first_frame, point_units, "
         "kind, n_markers, n_analog, imported_at, pitchlab_version, warnings, damage) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, coalesce(?9, 'pitch'), ?10, ?11, ?12, ?13, ?14, ?15)"},
        {&w->ins_marker,
         "INSERT INTO marker(trial_id, idx, label, subject, bare_label, model_name, description, point_kind, n_valid, "
         "samples, camera_mask) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"},
        {&w->ins_analog,
         "INSERT INTO analog_channel(trial_id, idx, label, description, units, rate, scale, offset, gen_scale, "
         "n_samples, samples) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"},
        {&w->ins_event,
         "INSERT INTO event(trial_id, label, context, time_s, frame, source) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"},
        {&w->ins_plate,
         "INSERT INTO force_platform(trial_id, idx, type, corners, origin, channels, cal_matrix) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"},
        {&w->ins_param,
         "INSERT INTO c3d_parameter(trial_id, group_name, name, type, dims, value, description, locked) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"},
        {&w->ins_manifest,
         "INSERT OR IGNORE INTO trial_manifest(path, pitcher_code, session_date, pitch_type, pitch_number, "
         "ball_speed_mps, kind, source) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 'name-pattern')"},
        {&w->ins_pose,
         "INSERT INTO segment_pose(trial_id, idx, label, ratio, n_valid, samples) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"},
    };
    for (size_t i = 0; i < sizeof s / sizeof s[0]; i++) {
        int rc = db_prepare(db, s[i].sql, s[i].st, err);
        if (rc) {
            ingest_writer_close(w);
            return rc;
        }
    }
    /* The manifest link of one trial, prepared here once rather than parsed for every trial
     * (its UPDATE with five subqueries costs more to prepare than to run). */
    const char *name = "sql/queries/link_manifest_path.sql", *tail = db_query_text(name);
    if (!tail) {
        ingest_writer_close(w);
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file %s", name);
    }
    while (*tail) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(db, tail, -1, &st, &tail) != SQLITE_OK) {
            int rc = db_fail(db, name, err);
            ingest_writer_close(w);
            return rc;
        }
        if (!st)
            continue;
        if (w->n_link == INGEST_WRITER_LINK_MAX) {
            sqlite3_finalize(st);
            ingest_writer_close(w);
            return pl_fail(err, PL_EDB, "%s: more than %d statements", name, INGEST_WRITER_LINK_MAX);
        }
        w->link[w->n_link++] = st;
    }
    return PL_OK;
}

void ingest_writer_close(ingest_writer *w)
{
    sqlite3_stmt *all[] = {w->del_trial,  w->ins_trial, w->ins_marker, w->ins_analog,
                           w->ins_event,  w->ins_plate, w->ins_param,  w->ins_manifest, w->ins_pose};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        sqlite3_finalize(all[i]);
    for (size_t i = 0; i < w->n_link; i++)
        sqlite3_finalize(w->link[i]);
    memset(w, 0, sizeof *w);
}

static int step(ingest_writer *w, sqlite3_stmt *st, const char *what, pl_err *err)
{
    return db_step_reset(w->db, st, what, err);
}

static int store_trial_row(ingest_writer *w, const ingest_trial_rec *r, long long *id, pl_err *err)
{
    sqlite3_stmt *st = w->ins_trial;
    char now[32];
    db_now(now, sizeof now);
    sqlite3_bind_text(st, 1, r->path, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 2, r->hash, -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)r->bytes);
    db_bind_real(st, 4, r->point_rate);
    db_bind_real(st, 5, r->analog_rate);
    sqlite3_bind_int64(st, 6, (sqlite3_int64)r->frames);
    sqlite3_bind_int64(st, 7, r->first_frame);
    db_bind_text(st, 8, r->point_units);
    db_bind_text(st, 9, r->naming.kind ? r->naming.kind : r->kind_from_name);
    sqlite3_bind_int64(st, 10, (sqlite3_int64)r->n_markers);
    sqlite3_bind_int64(st, 11, (sqlite3_int64)r->n_analog);
    sqlite3_bind_text(st, 12, now, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 13, w->version, -1, SQLITE_STATIC);
    db_bind_text(st, 14, r->warnings);
    db_bind_text(st, 15, r->damage);
    int rc = step(w, st, "storing the trial", err);
    *id = sqlite3_last_insert_rowid(w->db);
    return rc;
}

/* A series the worker encoded already (ingest_trial_rec_encode) is bound as it is. */
#define bind_encoded(st, i, blob, len, otherwise)                                                        \
    ((blob) ? sqlite3_bind_blob64((st), (i), (blob), (sqlite3_uint64)(len), SQLITE_STATIC) : (otherwise))

static int store_rows(ingest_writer *w, const ingest_trial_rec *r, long long id, pl_err *err)
{
    int rc = PL_OK;
    for (size_t i = 0; !rc && i < r->n_markers; i++) {
        const ingest_trial_rec_marker *m = &r->markers[i];
        sqlite3_stmt *st = w->ins_marker;
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_int64(st, 2, (sqlite3_int64)i);
        sqlite3_bind_text(st, 3, m->label, -1, SQLITE_STATIC);
        db_bind_text(st, 4, m->subject);
        sqlite3_bind_text(st, 5, m->bare_label, -1, SQLITE_STATIC);
        db_bind_text(st, 6, m->model_name);
        db_bind_text(st, 7, m->description);
        sqlite3_bind_text(st, 8, m->kind, -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 9, (sqlite3_int64)m->n_valid);
        if (bind_encoded(st, 10, m->blob, m->blob_len, db_bind_series_f32(st, 10, m->samples, r->frames * 4, 4)) ||
            bind_encoded(st, 11, m->cameras_blob, m->cameras_blob_len, db_bind_bytes(st, 11, m->cameras, r->frames))) {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
            rc = pl_fail(err, PL_ENOMEM, "out of memory encoding marker %s", m->label);
        } else {
            rc = step(w, st, "storing a marker", err);
        }
    }
    for (size_t i = 0; !rc && i < r->n_analog; i++) {
        const ingest_trial_rec_analog *a = &r->analog[i];
        sqlite3_stmt *st = w->ins_analog;
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_int64(st, 2, (sqlite3_int64)i);
        sqlite3_bind_text(st, 3, a->label, -1, SQLITE_STATIC);
        db_bind_text(st, 4, a->description);
        db_bind_text(st, 5, a->units);
        sqlite3_bind_double(st, 6, a->rate);
        sqlite3_bind_double(st, 7, a->scale);
        sqlite3_bind_double(st, 8, a->offset);
        sqlite3_bind_double(st, 9, a->gen_scale);
        sqlite3_bind_int64(st, 10, (sqlite3_int64)a->n_samples);
        if (bind_encoded(st, 11, a->blob, a->blob_len, db_bind_series_f32(st, 11, a->samples, a->n_samples, 1))) {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
            rc = pl_fail(err, PL_ENOMEM, "out of memory encoding analog channel %s", a->label);
        } else {
            rc = step(w, st, "storing an analog channel", err);
        }
    }
    for (size_t i = 0; !rc && i < r->n_poses; i++) {
        const ingest_trial_rec_pose *q = &r->poses[i];
        sqlite3_stmt *st = w->ins_pose;
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_int64(st, 2, (sqlite3_int64)i);
        sqlite3_bind_text(st, 3, q->label, -1, SQLITE_STATIC);
        sqlite3_bind_int64(st, 4, (sqlite3_int64)q->ratio);
        sqlite3_bind_int64(st, 5, (sqlite3_int64)q->n_valid);
        if (bind_encoded(st, 6, q->blob, q->blob_len, db_bind_series_f32(st, 6, q->samples, r->frames * 13, 13))) {
            sqlite3_reset(st);
            sqlite3_clear_bindings(st);
            rc = pl_fail(err, PL_ENOMEM, "out of memory encoding segment pose %s", q->label);
        } else {
            rc = step(w, st, "storing a segment pose", err);
        }
    }
    for (size_t i = 0; !rc && i < r->n_events; i++) {
        const ingest_trial_rec_event *e = &r->events[i];
        sqlite3_stmt *st = w->ins_event;
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_text(st, 2, e->label, -1, SQLITE_STATIC);
        db_bind_text(st, 3, e->context);
        sqlite3_bind_double(st, 4, e->time);
        if (e->frame >= 0)
            sqlite3_bind_int64(st, 5, e->frame);
        sqlite3_bind_text(st, 6, e->source, -1, SQLITE_STATIC);
        rc = step(w, st, "storing an event", err);
    }
    for (size_t i = 0; !rc && i < r->n_plates; i++) {
        const ingest_trial_rec_plate *p = &r->plates[i];
        sqlite3_stmt *st = w->ins_plate;
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_int64(st, 2, (sqlite3_int64)i);
        sqlite3_bind_int(st, 3, p->type);
        sqlite3_bind_text(st, 4, p->corners, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 5, p->origin, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 6, p->channels, -1, SQLITE_STATIC);
        db_bind_text(st, 7, p->cal_matrix);
        rc = step(w, st, "storing a force platform", err);
    }
    for (size_t i = 0; !rc && i < r->n_params; i++) {
        const ingest_trial_rec_param *p = &r->params[i];
        sqlite3_stmt *st = w->ins_param;
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_text(st, 2, p->group, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 3, p->name, -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 4, p->type);
        sqlite3_bind_text(st, 5, p->dims, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 6, p->value, -1, SQLITE_STATIC);
        db_bind_text(st, 7, p->description);
        sqlite3_bind_int(st, 8, p->locked);
        rc = step(w, st, "storing a parameter", err);
    }
    return rc;
}

/* A --name-pattern match becomes a manifest row unless trials.csv already described the
 * file (the CSV is the more deliberate source), plus the anthropometrics it carried. */
static int store_naming(ingest_writer *w, const ingest_trial_rec *r, pl_err *err)
{
    const ingest_trial_rec_naming *nm = &r->naming;
    if (!nm->pitcher)
        return PL_OK;
    sqlite3_stmt *st = w->ins_manifest;
    sqlite3_bind_text(st, 1, r->path, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 2, nm->pitcher, -1, SQLITE_STATIC);
    db_bind_text(st, 3, nm->session);
    db_bind_text(st, 4, nm->pitch_type);
    if (nm->pitch_number > 0)
        sqlite3_bind_int64(st, 5, nm->pitch_number);
    db_bind_real(st, 6, nm->ball_speed_mps);
    db_bind_text(st, 7, nm->kind ? nm->kind : r->kind_from_name);
    int rc = step(w, st, "storing the file-name fields", err);
    if (rc || (!isfinite(nm->height_m) && !isfinite(nm->mass_kg)))
        return rc;
    sqlite3_stmt *a;
    rc = db_prepare(w->db, "INSERT OR IGNORE INTO pitcher(code) VALUES (?1)", &a, err);
    if (rc)
        return rc;
    sqlite3_bind_text(a, 1, nm->pitcher, -1, SQLITE_STATIC);
    int s = sqlite3_step(a);
    sqlite3_finalize(a);
    if (s != SQLITE_DONE)
        return db_fail(w->db, "storing the pitcher", err);
    rc = db_prepare(w->db,
                    "INSERT OR IGNORE INTO anthropometrics(pitcher_id, measured_on, height_m, mass_kg, source) "
                    "SELECT id, ?2, ?3, ?4, 'name-pattern' FROM pitcher WHERE code = ?1",
                    &a, err);
    if (rc)
        return rc;
    sqlite3_bind_text(a, 1, nm->pitcher, -1, SQLITE_STATIC);
    db_bind_text(a, 2, nm->session_is_date ? nm->session : NULL); /* a session number is no date */
    db_bind_real(a, 3, nm->height_m);
    db_bind_real(a, 4, nm->mass_kg);
    s = sqlite3_step(a);
    sqlite3_finalize(a);
    return s == SQLITE_DONE ? PL_OK : db_fail(w->db, "storing anthropometrics from the file name", err);
}

int ingest_writer_store(ingest_writer *w, const ingest_trial_rec *r, long long old_id, pl_err *err)
{
    int rc = db_begin(w->db, err);
    if (rc)
        return rc;
    if (old_id) {
        sqlite3_bind_int64(w->del_trial, 1, old_id);
        rc = step(w, w->del_trial, "removing the replaced trial", err);
    }
    long long id = 0;
    if (!rc)
        rc = store_trial_row(w, r, &id, err);
    if (!rc)
        rc = store_rows(w, r, id, err);
    if (!rc)
        rc = store_naming(w, r, err);
    for (size_t i = 0; !rc && i < w->n_link; i++) {
        sqlite3_stmt *st = w->link[i];
        if (sqlite3_bind_parameter_count(st) >= 1)
            sqlite3_bind_text(st, 1, r->path, -1, SQLITE_STATIC);
        rc = step(w, st, "linking the trial to its manifest row", err);
    }
    if (!rc)
        rc = db_commit(w->db, err);
    if (rc)
        db_rollback(w->db);
    return rc;
}

int ingest_link_manifest(sqlite3 *db, const char *path, pl_err *err)
{
    /* One trial: the form that reaches its rows through the path index (not a manifest scan). */
    return db_run_script(db, path ? "sql/queries/link_manifest_path.sql" : "sql/queries/link_manifest.sql", path, err);
}
