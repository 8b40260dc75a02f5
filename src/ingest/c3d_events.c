/* c3d_events.c - `pitchlab c3d write-events` (c3d_events.h): a trial's C3D file written
 * again with the computed pitch events in its EVENT group.
 *
 * The copy is re-encoded by importers/c3d_write.c (Intel, floating point): every point
 * (coordinates, residuals, camera masks, labels, descriptions and kinds), every analog
 * channel (scaled values with their scale and offset), the force plates, the file's own
 * events, and every parameter of the groups the writer does not generate itself, so a file
 * read back holds the same values.  Not carried over: parameters of the generated groups
 * (POINT, ANALOG, FORCE_PLATFORM, EVENT, TRIAL, SUBJECTS, MANUFACTURER) beyond the ones the
 * writer rebuilds, and parameters whose names are not upper-case C3D names.  Events written
 * by an earlier run (description starting "pitchlab:") are replaced. */
#include "ingest/c3d_events.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "c3d.h"
#include "c3d_write.h"
#include "base/db.h"

#define C3DEV_TAG "pitchlab:"

static int generated_group(const char *g)
{
    static const char *const gen[] = {"POINT", "ANALOG", "FORCE_PLATFORM", "EVENT", "TRIAL", "SUBJECTS",
                                      "MANUFACTURER"};
    for (size_t i = 0; i < sizeof gen / sizeof gen[0]; i++)
        if (!strcasecmp(g, gen[i]))
            return 1;
    return 0;
}

static int c3d_name_ok(const char *s)
{
    if (!*s || strlen(s) > 127)
        return 0;
    for (; *s; s++)
        if (!(isupper((unsigned char)*s) || isdigit((unsigned char)*s) || *s == '_'))
            return 0;
    return 1;
}

typedef struct ev_row {
    char name[8];
    long long frame;
} ev_row;

int ingest_c3d_events_write(sqlite3 *db, long long trial_id, const char *out_path, size_t *n_written, pl_err *err)
{
    *n_written = 0;
    sqlite3_stmt *st;
    const char *sql = db_query_text("sql/queries/export_trial.sql");
    if (!sql)
        return pl_fail(err, PL_ENOTFOUND, "no compiled-in SQL file sql/queries/export_trial.sql");
    int rc = db_prepare(db, sql, &st, err);
    if (rc)
        return rc;
    sqlite3_bind_int64(st, 1, trial_id);
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return pl_fail(err, PL_ENOTFOUND, "no trial %lld", trial_id);
    }
    char *path = strdup((const char *)sqlite3_column_text(st, 7));
    char throws = sqlite3_column_text(st, 3) ? (char)sqlite3_column_text(st, 3)[0] : 'R';
    sqlite3_finalize(st);
    if (!path)
        return pl_fail(err, PL_ENOMEM, "out of memory");
    ev_row ev[4];
    size_t nev = 0;
    if ((rc = db_prepare(db, db_query_text("sql/queries/export_events.sql"), &st, err))) {
        free(path);
        return rc;
    }
    sqlite3_bind_int64(st, 1, trial_id);
    while (nev < 4 && sqlite3_step(st) == SQLITE_ROW) {
        const char *name = (const char *)sqlite3_column_text(st, 0);
        /* The four pitch events only: the foot events are not what Nexus users mark. */
        if (!name || (strcmp(name, "FC") && strcmp(name, "MER") && strcmp(name, "BR") && strcmp(name, "MIR")))
            continue;
        snprintf(ev[nev].name, sizeof ev[nev].name, "%s", name);
        ev[nev].frame = sqlite3_column_int64(st, 1);
        nev++;
    }
    sqlite3_finalize(st);
    if (nev == 0) {
        rc = pl_fail(err, PL_EDATA, "trial %lld has no computed pitch events (run: pitchlab compute)", trial_id);
        free(path);
        return rc;
    }
    size_t len = strlen(path);
    if (len < 4 || strcasecmp(path + len - 4, ".c3d")) {
        rc = pl_fail(err, PL_EUNSUPPORTED, "trial %lld was not imported from a C3D file (%s)", trial_id, path);
        free(path);
        return rc;
    }
    c3d_file *f;
    c3d_error cerr;
    if (c3d_open_path(path, NULL, &f, &cerr) != C3D_OK) {
        rc = pl_fail(err, PL_EIO, "%s: %s", path, cerr.message);
        free(path);
        return rc;
    }
    const c3d_info *in = c3d_get_info(f);
    size_t np = in->n_points, nf = in->n_frames, na = in->n_analog;
    const c3d_point *pts = c3d_points(f);
    const float *xyz = c3d_point_xyz(f), *res = c3d_point_residual(f);
    const uint8_t *cam = c3d_point_cameras(f), *flags = c3d_point_flags(f);
    const c3d_analog_channel *ach = c3d_analog_channels(f);
    size_t nfev, nfp;
    const c3d_event *fev = c3d_events(f, &nfev);
    const c3d_force_plate *fp = c3d_force_plates(f, &nfp);
    size_t npar = c3d_param_count(f);

    float *points = malloc(((nf * np) > 0 ? nf * np : 1) * 4 * sizeof *points);
    uint8_t *masks = malloc((nf * np) > 0 ? nf * np : 1);
    const char **plabels = calloc(np ? np : 1, sizeof *plabels);
    const char **pdesc = calloc(np ? np : 1, sizeof *pdesc);
    unsigned char *pkinds = calloc(np ? np : 1, 1);
    const char **alabels = calloc(na ? na : 1, sizeof *alabels);
    const char **adesc = calloc(na ? na : 1, sizeof *adesc);
    const char **aunits = calloc(na ? na : 1, sizeof *aunits);
    float *ascale = calloc(na ? na : 1, sizeof *ascale);
    int16_t *aoffset = calloc(na ? na : 1, sizeof *aoffset);
    c3dw_event *wev = calloc(nfev + 4, sizeof *wev);
    c3dw_force_plate *wfp = calloc(nfp ? nfp : 1, sizeof *wfp);
    float *cal = calloc((nfp ? nfp : 1) * C3DW_FP_MAX_CHANNELS * C3DW_FP_MAX_CHANNELS, sizeof *cal);
    c3dw_param *wp = calloc(npar ? npar : 1, sizeof *wp);
    void **pdata = calloc(npar ? npar : 1, sizeof *pdata);
    if (!points || !masks || !plabels || !pdesc || !pkinds || !alabels || !adesc || !aunits || !ascale || !aoffset ||
        !wev || !wfp || !cal || !wp || !pdata) {
        rc = pl_fail(err, PL_ENOMEM, "out of memory for %s", path);
        goto out;
    }
    for (size_t s = 0; s < nf * np; s++) {
        int ok = flags[s] & C3D_SAMPLE_VALID;
        points[4 * s] = xyz[3 * s];
        points[4 * s + 1] = xyz[3 * s + 1];
        points[4 * s + 2] = xyz[3 * s + 2];
        points[4 * s + 3] = ok ? res[s] : -1.0f;
        masks[s] = ok ? (uint8_t)(cam[s] & 0x7f) : 0;
    }
    for (size_t p = 0; p < np; p++) {
        plabels[p] = pts[p].label;
        pdesc[p] = pts[p].description;
        pkinds[p] = (unsigned char)pts[p].kind;
    }
    for (size_t c = 0; c < na; c++) {
        alabels[c] = ach[c].label;
        adesc[c] = ach[c].description;
        aunits[c] = ach[c].units;
        ascale[c] = ach[c].scale != 0 ? (float)ach[c].scale : 1.0f;
        aoffset[c] = (int16_t)lround(fmax(-32768, fmin(32767, ach[c].offset)));
    }
    size_t nw = 0;
    for (size_t i = 0; i < nfev; i++) {
        if (!strncmp(fev[i].description, C3DEV_TAG, strlen(C3DEV_TAG)))
            continue;
        if (fev[i].source == C3D_EVENT_HEADER) {
            /* A header event also listed in the EVENT group would appear twice. */
            int dup = 0;
            for (size_t j = 0; j < nfev; j++)
                dup |= fev[j].source == C3D_EVENT_GROUP && fabs(fev[j].time - fev[i].time) < 1e-6;
            if (dup)
                continue;
        }
        wev[nw++] = (c3dw_event){.label = fev[i].label, .context = fev[i].context, .description = fev[i].description,
                                 .subject = fev[i].subject, .time = fev[i].time, .icon_id = 0};
    }
    /* The lead foot is the glove side: left for a right-hander. */
    const char *lead = throws == 'L' ? "Right" : "Left";
    for (size_t k = 0; k < nev; k++) {
        c3dw_event *e = &wev[nw++];
        double frame_no = (double)in->first_frame + (double)ev[k].frame; /* 1-based, the file's numbering */
        e->time = (frame_no - 1.0) / in->point_rate;
        if (!strcmp(ev[k].name, "FC")) {
            e->label = "Foot Strike";
            e->context = lead;
            e->description = C3DEV_TAG " lead-foot contact (FC)";
        } else {
            e->context = "General";
            e->label = !strcmp(ev[k].name, "MER") ? "MER" : !strcmp(ev[k].name, "BR") ? "Ball Release" : "MIR";
            e->description = !strcmp(ev[k].name, "MER")  ? C3DEV_TAG " maximal external rotation (MER)"
                             : !strcmp(ev[k].name, "BR") ? C3DEV_TAG " ball release (BR)"
                                                         : C3DEV_TAG " maximal internal rotation (MIR)";
        }
    }
    for (size_t i = 0; i < nfp; i++) {
        c3dw_force_plate *w = &wfp[i];
        w->type = fp[i].type;
        w->n_channels = fp[i].n_channels > C3DW_FP_MAX_CHANNELS ? C3DW_FP_MAX_CHANNELS : fp[i].n_channels;
        for (size_t c = 0; c < w->n_channels; c++)
            w->channel[c] = fp[i].channel[c];
        for (int c = 0; c < 4; c++)
            for (int j = 0; j < 3; j++)
                w->corners[c][j] = (float)fp[i].corners[c][j];
        for (int j = 0; j < 3; j++)
            w->origin[j] = (float)fp[i].origin[j];
        if (fp[i].has_cal_matrix && fp[i].cal_rows == w->n_channels && fp[i].cal_cols == w->n_channels) {
            float *m = cal + i * C3DW_FP_MAX_CHANNELS * C3DW_FP_MAX_CHANNELS;
            for (size_t r = 0; r < w->n_channels * w->n_channels; r++)
                m[r] = (float)fp[i].cal_matrix[r];
            w->cal_matrix = m;
        }
    }
    size_t nwp = 0;
    for (size_t i = 0; i < npar; i++) {
        const c3d_param *p = c3d_param_at(f, i);
        if (!*p->group || generated_group(p->group) || !c3d_name_ok(p->group) || !c3d_name_ok(p->name) ||
            p->n_dims > C3DW_MAX_DIMS || c3d_param_find(f, p->group, p->name) != p)
            continue;
        c3dw_param *w = &wp[nwp];
        w->group = p->group;
        w->name = p->name;
        w->description = p->description;
        w->locked = p->locked;
        w->n_dims = p->n_dims;
        size_t count = 1;
        for (size_t d = 0; d < p->n_dims; d++) {
            w->dims[d] = p->dims[d];
            count *= p->dims[d];
        }
        if (p->type == C3D_TYPE_CHAR) {
            w->type = C3DW_TYPE_CHAR;
            if (p->raw_size != count)
                continue;
            w->data = p->raw;
        } else if (p->type == C3D_TYPE_FLOAT) {
            w->type = C3DW_TYPE_FLOAT;
            float *v = malloc((count ? count : 1) * sizeof *v);
            if (!v) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for %s", path);
                goto out;
            }
            for (size_t k = 0; k < count && k < p->n_values; k++)
                v[k] = (float)p->values[k];
            w->data = pdata[i] = v;
        } else if (p->type == C3D_TYPE_INT) {
            w->type = C3DW_TYPE_INT;
            int16_t *v = malloc((count ? count : 1) * sizeof *v);
            if (!v) {
                rc = pl_fail(err, PL_ENOMEM, "out of memory for %s", path);
                goto out;
            }
            for (size_t k = 0; k < count && k < p->n_values; k++)
                v[k] = (int16_t)p->values[k];
            w->data = pdata[i] = v;
        } else {
            w->type = C3DW_TYPE_BYTE;
            if (p->raw_size != count)
                continue;
            w->data = p->raw;
        }
        nwp++;
    }
    c3dw_trial t = {0};
    t.point_rate = in->point_rate;
    t.n_frames = nf;
    t.first_frame = in->first_frame;
    t.max_interp_gap = c3d_get_header(f)->max_interp_gap;
    t.n_points = np;
    t.point_labels = plabels;
    t.point_descriptions = pdesc;
    t.point_kinds = pkinds;
    t.point_units = in->point_units;
    t.points = points;
    t.camera_masks = masks;
    t.n_analog = na;
    t.analog_samples = in->analog_samples;
    t.analog_labels = alabels;
    t.analog_descriptions = adesc;
    t.analog_units = aunits;
    t.analog = c3d_analog_scaled(f);
    t.analog_scale = ascale;
    t.analog_offset = aoffset;
    t.analog_gen_scale = (float)in->analog_gen_scale;
    t.n_events = nw;
    t.events = wev;
    t.n_force_plates = nfp;
    t.force_plates = wfp;
    t.n_params = nwp;
    t.params = wp;
    c3dw_error werr;
    if (c3dw_write_file(&t, out_path, 0, &werr) != C3DW_OK)
        rc = pl_fail(err, PL_EIO, "%s: %s", out_path, werr.message);
    else
        *n_written = nev;
out:
    for (size_t i = 0; pdata && i < npar; i++)
        free(pdata[i]);
    free(pdata);
    free(wp);
    free(cal);
    free(wfp);
    free(wev);
    free(aoffset);
    free(ascale);
    free(aunits);
    free(adesc);
    free(alabels);
    free(pkinds);
    free(pdesc);
    free(plabels);
    free(masks);
    free(points);
    c3d_close(f);
    free(path);
    return rc;
}
