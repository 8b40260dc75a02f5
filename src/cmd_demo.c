/* cmd_demo.c - `pitchlab demo`: the pipeline that exists so far, on data pitchlab writes
 * itself.  It writes a small cohort of C3D trials with the C3D writer (the Appendix B
 * markers of a right arm swinging through a throw-like arc about the shoulder, a force
 * plate whose vertical force rises at foot contact, foot-strike and release events), a
 * subjects.csv and a trials.csv, imports all three into DIR/pitchlab.db and prints what was
 * imported.  The motion is geometric, not a model of pitching mechanics; the synthetic
 * pitching cohort of issue 6 is the realistic generator. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "c3d_write.h"
#include "cli.h"
#include "db.h"
#include "ingest.h"

#define DEMO_PITCHERS 3
#define DEMO_PITCHES 2
#define DEMO_RATE 250.0
#define DEMO_FRAMES 250
#define DEMO_ANALOG_PER_FRAME 4

static const char *const demo_markers[] = {"C7",   "T10",  "CLAV", "STRN", "RSAA", "RSAC", "RSPC", "RELB",
                                           "REMP", "RWRA", "RWRB", "RFIN", "LANK", "LHEE", "LTOE", "BALL1",
                                           "BALL2"};
#define DEMO_NMARKERS (sizeof demo_markers / sizeof demo_markers[0])

/* One trial: the arm rotates about the shoulder by an angle that sweeps smoothly through
 * the throw; speed scales the sweep so faster pitches swing faster. */
static int write_trial(const char *path, double height, double speed, int curve, c3dw_error *cerr)
{
    static float pts[DEMO_FRAMES * DEMO_NMARKERS * 4];
    static float analog[DEMO_FRAMES * DEMO_ANALOG_PER_FRAME * 6];
    double sh = 0.82 * height * 1000.0, up = 0.186 * height * 1000.0, fo = 0.146 * height * 1000.0;
    double fc_t = 0.40, br_t = 0.55;
    for (size_t f = 0; f < DEMO_FRAMES; f++) {
        double t = (double)f / DEMO_RATE;
        double s = 1.0 / (1.0 + exp(-(t - br_t) * (curve ? 30.0 : 36.0)));
        double a = -2.2 + 3.6 * s;               /* arm angle in the sagittal plane */
        double ex = cos(a), ez = sin(a);
        double elbow[3] = {up * ex, -180.0, sh + up * ez};
        double wrist[3] = {elbow[0] + fo * ex, -180.0, elbow[2] + fo * ez};
        double ball_off = t > br_t ? (t - br_t) * speed * 1000.0 : 0.0;
        double m[DEMO_NMARKERS][3] = {
            {-60, 0, sh + 40},   {-80, 0, sh - 300}, {60, 0, sh - 20},  {90, 0, sh - 180},
            {-30, -190, sh + 20}, {0, -190, sh + 30}, {-50, -170, sh + 10},
            {elbow[0], elbow[1] - 35, elbow[2]}, {elbow[0], elbow[1] + 35, elbow[2]},
            {wrist[0], wrist[1] - 25, wrist[2]}, {wrist[0], wrist[1] + 25, wrist[2]},
            {wrist[0] + 80 * ex, -180, wrist[2] + 80 * ez},
            {600, 150, 80}, {540, 150, 60}, {760, 150, 40},
            {wrist[0] + 100 * ex + ball_off, -165, wrist[2] + 100 * ez},
            {wrist[0] + 100 * ex + ball_off, -195, wrist[2] + 100 * ez},
        };
        for (size_t p = 0; p < DEMO_NMARKERS; p++) {
            float *o = &pts[(f * DEMO_NMARKERS + p) * 4];
            o[0] = (float)m[p][0];
            o[1] = (float)m[p][1];
            o[2] = (float)m[p][2];
            o[3] = 0.5f;
        }
        for (size_t k = 0; k < DEMO_ANALOG_PER_FRAME; k++) {
            double tk = t + (double)k / (DEMO_RATE * DEMO_ANALOG_PER_FRAME);
            float *o = &analog[(f * DEMO_ANALOG_PER_FRAME + k) * 6];
            memset(o, 0, 6 * sizeof *o);
            o[2] = tk < fc_t ? 0.0f : (float)(-900.0 * (1.0 - exp(-(tk - fc_t) * 40.0)));
        }
    }
    static const char *const alabels[] = {"Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1"};
    static const char *const aunits[] = {"N", "N", "N", "Nmm", "Nmm", "Nmm"};
    c3dw_event ev[2] = {{.label = "Foot Strike", .context = "Left", .time = fc_t},
                        {.label = "Ball Release", .context = "Right", .time = br_t}};
    c3dw_force_plate fp = {.type = 2, .n_channels = 6, .channel = {1, 2, 3, 4, 5, 6},
                           .corners = {{900, 400, 0}, {300, 400, 0}, {300, -200, 0}, {900, -200, 0}}};
    c3dw_trial tr = {
        .point_rate = DEMO_RATE, .n_frames = DEMO_FRAMES, .n_points = DEMO_NMARKERS,
        .point_labels = demo_markers, .point_units = "mm", .points = pts,
        .n_analog = 6, .analog_samples = DEMO_ANALOG_PER_FRAME, .analog_labels = alabels,
        .analog_units = aunits, .analog = analog, .n_events = 2, .events = ev,
        .n_force_plates = 1, .force_plates = &fp,
    };
    return c3dw_write_file(&tr, path, 0, cerr);
}

static int write_cohort(cli_ctx *ctx, const char *dir, pl_err *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/subjects.csv", dir);
    FILE *subj = fopen(path, "w");
    if (!subj)
        return pl_fail(err, PL_EIO, "%s: %s", path, strerror(errno));
    snprintf(path, sizeof path, "%s/trials.csv", dir);
    FILE *tri = fopen(path, "w");
    if (!tri) {
        fclose(subj);
        return pl_fail(err, PL_EIO, "%s: %s", path, strerror(errno));
    }
    fputs("pitcher,throws,height_cm,mass_kg,level\n", subj);
    fputs("file,pitcher,session_date,pitch_type,pitch_number,ball_speed_mph\n", tri);
    static const char *const types[] = {"FF", "CB"};
    int rc = PL_OK;
    for (int p = 0; !rc && p < DEMO_PITCHERS; p++) {
        double height = 1.80 + 0.05 * p, mass = 82.0 + 6.5 * p;
        fprintf(subj, "P%03d,%c,%.1f,%.1f,college\n", p + 1, p == 2 ? 'L' : 'R', height * 100, mass);
        for (int t = 0; !rc && t < 2; t++)
            for (int k = 0; !rc && k < DEMO_PITCHES; k++) {
                double mph = (t ? 74.0 : 86.0) + 1.5 * p - 0.7 * k;
                char name[64];
                snprintf(name, sizeof name, "P%03d_%s_%02d.c3d", p + 1, types[t], k + 1);
                snprintf(path, sizeof path, "%s/%s", dir, name);
                c3dw_error cerr;
                if (write_trial(path, height, mph * 0.44704, t, &cerr) != 0)
                    rc = pl_fail(err, PL_EIO, "%s: %s", path, cerr.message);
                fprintf(tri, "%s,P%03d,2026-12-01,%s,%d,%.1f\n", name, p + 1, types[t], k + 1, mph);
            }
    }
    if (fclose(subj) != 0 || fclose(tri) != 0)
        rc = rc ? rc : pl_fail(err, PL_EIO, "%s: write error", dir);
    if (!rc)
        fprintf(ctx->out, "wrote %d C3D trials, subjects.csv and trials.csv to %s\n",
                DEMO_PITCHERS * 2 * DEMO_PITCHES, dir);
    return rc;
}

static int print_summary(cli_ctx *ctx, sqlite3 *db, pl_err *err)
{
    sqlite3_stmt *st;
    int rc = db_prepare(db, db_query_text("sql/queries/demo_summary.sql"), &st, err);
    if (rc)
        return rc;
    fprintf(ctx->out, "\n%-6s %-6s %6s %8s %5s %6s %7s %8s %7s %7s\n", "pitcher", "throws", "mass", "type", "pitch",
            "speed", "frames", "markers", "analog", "events");
    while (sqlite3_step(st) == SQLITE_ROW)
        fprintf(ctx->out, "%-7s %-6s %6.1f %8s %5d %6.1f %7d %8d %7d %7d\n", sqlite3_column_text(st, 0),
                sqlite3_column_text(st, 1), sqlite3_column_double(st, 2), sqlite3_column_text(st, 3),
                sqlite3_column_int(st, 4), sqlite3_column_double(st, 5), sqlite3_column_int(st, 6),
                sqlite3_column_int(st, 7), sqlite3_column_int(st, 8), sqlite3_column_int(st, 9));
    sqlite3_finalize(st);
    return PL_OK;
}

int cmd_demo(cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    const char *dir = "demo";
    if (cli_take_value(&argc, argv, "--dir", &dir, err) < 0)
        return PL_EUSAGE;
    int rc = cli_no_more_options(argc, argv, "demo", err);
    if (rc)
        return rc;
    if (argc > 1)
        return pl_fail(err, PL_EUSAGE, "demo takes no arguments but --dir (see: pitchlab help demo)");
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return pl_fail(err, PL_EIO, "%s: %s", dir, strerror(errno));
    if ((rc = write_cohort(ctx, dir, err)))
        return rc;
    char dbpath[4096], csv[4096];
    snprintf(dbpath, sizeof dbpath, "%s/pitchlab.db", dir);
    sqlite3 *db;
    if ((rc = db_open(dbpath, DB_OPEN_CREATE, &db, err)))
        return rc;
    size_t n;
    snprintf(csv, sizeof csv, "%s/subjects.csv", dir);
    rc = ingest_subjects_csv(db, csv, &n, err);
    if (!rc) {
        snprintf(csv, sizeof csv, "%s/trials.csv", dir);
        rc = ingest_trials_csv(db, csv, &n, err);
    }
    if (!rc) {
        ingest_options o = {.msg = ctx->msg, .progress = 1};
        ingest_stats st;
        char *paths[] = {(char *)dir};
        rc = ingest_c3d(db, paths, 1, &o, &st, err);
        if (!rc)
            fprintf(ctx->out, "imported %zu trials (%zu unchanged) into %s\n", st.imported, st.unchanged, dbpath);
    }
    if (!rc)
        rc = print_summary(ctx, db, err);
    db_close(db);
    return rc;
}
