/* test_kin_inputs.c - the leaves that turn a trial's stored inputs into kin_trial_input's
 * arrays, without SQLite: a force plate's vertical force (kin_plates_fz) against the channel
 * sums of kin/lower.h's rules, the plates under the feet (kin_plates_feet) on two plates whose
 * loading order is known, the poses of a markerless trial picked by label (kin_trial_poses)
 * against the four points of an axis-aligned pose, and the throw direction (kin_trial_throw_dir).
 * Every expected value is written out from the definitions in the headers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kin/lower.h"
#include "kin/plates.h"
#include "kin/segpose.h"
#include "kin/trial.h"

#define NS 40

/* Channel c, sample k: a value no two channels share, so a wrong channel shows. */
static double chan_value(size_t c, size_t k) { return (double)(c + 1) * 10.0 + 0.25 * (double)k; }

static void fill_channels(double ch[][NS], size_t nch, const double **ptr, size_t *n)
{
    for (size_t c = 0; c < nch; c++) {
        for (size_t k = 0; k < NS; k++)
            ch[c][k] = chan_value(c, k);
        ptr[c] = ch[c];
        n[c] = NS;
    }
}

static void test_fz_types(void **state)
{
    (void)state;
    double ch[8][NS], fz[NS];
    const double *p[8];
    size_t n[8], nfz = 0;
    fill_channels(ch, 8, p, n);
    /* Types 1 and 2: channel Fz, the third. */
    for (int type = 1; type <= 2; type++) {
        assert_int_equal(kin_plates_fz(type, p, n, 6, NULL, 0, fz, &nfz), KIN_LOWER_OK);
        assert_int_equal(nfz, NS);
        for (size_t k = 0; k < NS; k++)
            assert_true(fz[k] == chan_value(2, k));
    }
    /* Type 3: fz1 + fz2 + fz3 + fz4, positions 4..7. */
    assert_int_equal(kin_plates_fz(3, p, n, 8, NULL, 0, fz, &nfz), KIN_LOWER_OK);
    for (size_t k = 0; k < NS; k++)
        assert_true(fabs(fz[k] - (chan_value(4, k) + chan_value(5, k) + chan_value(6, k) + chan_value(7, k))) < 1e-12);
    /* Type 4: row 2 of a 6-channel matrix padded to 8 x 8 (C3D pads to the file's largest
     * plate): Fz = 0.5 ch0 - 2 ch2 + 3 ch5. */
    double cal[64] = {0};
    cal[2 * 8 + 0] = 0.5;
    cal[2 * 8 + 2] = -2;
    cal[2 * 8 + 5] = 3;
    cal[2 * 8 + 6] = 100; /* a padding column: beyond the plate's channels, never read */
    assert_int_equal(kin_plates_fz(4, p, n, 6, cal, 64, fz, &nfz), KIN_LOWER_OK);
    for (size_t k = 0; k < NS; k++)
        assert_true(fabs(fz[k] - (0.5 * chan_value(0, k) - 2 * chan_value(2, k) + 3 * chan_value(5, k))) < 1e-12);
    /* Type 4 without a matrix, or with one of no usable row length: channel Fz. */
    assert_int_equal(kin_plates_fz(4, p, n, 6, NULL, 0, fz, &nfz), KIN_LOWER_OK);
    assert_true(fz[7] == chan_value(2, 7));
    assert_int_equal(kin_plates_fz(4, p, n, 6, cal, 5, fz, &nfz), KIN_LOWER_OK);
    assert_true(fz[7] == chan_value(2, 7));
    /* A matrix whose Fz row weighs nothing. */
    double zero[36] = {0};
    assert_int_equal(kin_plates_fz(4, p, n, 6, zero, 36, fz, &nfz), KIN_LOWER_EEMPTY);
}

static void test_fz_refusals(void **state)
{
    (void)state;
    double ch[8][NS], fz[NS];
    const double *p[8];
    size_t n[8], nfz = 0;
    fill_channels(ch, 8, p, n);
    assert_int_equal(kin_plates_fz(2, p, n, 2, NULL, 0, fz, &nfz), KIN_LOWER_ETYPE); /* no Fz channel */
    assert_int_equal(kin_plates_fz(3, p, n, 7, NULL, 0, fz, &nfz), KIN_LOWER_ETYPE);
    assert_int_equal(kin_plates_fz(4, p, n, 5, NULL, 0, fz, &nfz), KIN_LOWER_ETYPE);
    assert_int_equal(kin_plates_fz(5, p, n, 8, NULL, 0, fz, &nfz), KIN_LOWER_ETYPE);
    /* A channel the sum does not weigh may be missing; one it weighs may not. */
    p[0] = NULL;
    assert_int_equal(kin_plates_fz(2, p, n, 6, NULL, 0, fz, &nfz), KIN_LOWER_OK);
    p[0] = ch[0];
    p[5] = NULL;
    assert_int_equal(kin_plates_fz(3, p, n, 8, NULL, 0, fz, &nfz), KIN_LOWER_EARG);
    p[5] = ch[5];
    n[6] = NS - 1; /* fz3 shorter than fz1 */
    assert_int_equal(kin_plates_fz(3, p, n, 8, NULL, 0, fz, &nfz), KIN_LOWER_EARG);
    n[0] = NS - 1; /* an unweighed channel's length does not matter */
    n[6] = NS;
    assert_int_equal(kin_plates_fz(3, p, n, 8, NULL, 0, fz, &nfz), KIN_LOWER_OK);
}

/* Two type-2 plates with axis-aligned corners (plate axes = lab axes): the rear foot's, loaded
 * (700 N) from the first sample, and the lead foot's, loaded (1000 N, 100 N braking in -x) from
 * sample 25.  The lead plate is the one loaded last; each foot's lab force is its channels. */
static void test_feet(void **state)
{
    (void)state;
    static double ch[2][6][NS];
    const double corners[12] = {0.3, 0.2, 0, -0.3, 0.2, 0, -0.3, -0.2, 0, 0.3, -0.2, 0};
    kin_plates_plate pl[3];
    memset(pl, 0, sizeof pl);
    for (int k = 0; k < 2; k++) {
        pl[k].type = 2;
        pl[k].n_chan = 6;
        pl[k].corners = corners;
        for (int c = 0; c < 6; c++) {
            for (size_t s = 0; s < NS; s++) {
                double v = 0;
                if (k == 0 && c == 2)
                    v = 700;
                if (k == 1 && s >= 25)
                    v = c == 2 ? 1000 : c == 0 ? -100 : 0;
                ch[k][c][s] = v;
            }
            pl[k].chan[c] = ch[k][c];
            pl[k].n[c] = NS;
        }
    }
    /* A third plate that cannot be read (a missing channel): it takes no part. */
    pl[2] = pl[1];
    pl[2].chan[4] = NULL;
    pl[2].corners = NULL;
    kin_plates_result r;
    assert_int_equal(kin_plates_feet(pl, 3, 1, 20, &r), 0);
    assert_non_null(r.fz);
    assert_int_equal(r.n_fz, NS);
    assert_true(r.fz[24] == 0 && r.fz[25] == 1000);
    /* The unreadable third plate's Fz channel is there, so it is a candidate for the lead
     * plate's vertical force; loaded at the same sample as plate 1, it wins the tie (the later
     * plate, kin/trial.h), with plate 1's force. */
    assert_int_equal(r.grf_plate[0], 1);
    assert_int_equal(r.grf_plate[1], 0);
    assert_int_equal(r.n_grf, NS);
    assert_true(r.grf[0][3 * 30 + 0] == -100 && r.grf[0][3 * 30 + 1] == 0 && r.grf[0][3 * 30 + 2] == 1000);
    assert_true(r.grf[1][3 * 3 + 2] == 700);
    kin_plates_result_free(&r);
    assert_null(r.fz);
    /* Without the vertical force (an analog rate that is no whole multiple of the frame rate). */
    assert_int_equal(kin_plates_feet(pl, 2, 0, 20, &r), 0);
    assert_null(r.fz);
    assert_int_equal(r.grf_plate[0], 1);
    kin_plates_result_free(&r);
    assert_int_equal(kin_plates_feet(pl, 0, 1, 20, &r), 0);
    assert_null(r.fz);
    assert_null(r.grf[0]);
    assert_int_equal(r.grf_plate[0], -1);
    kin_plates_result_free(&r);
}

/* A stored pose (x, y, z axes, origin, reliability) aligned with the lab, at origin o. */
static void pose_row(float *s, size_t n, const double o[3], float reliability)
{
    for (size_t i = 0; i < n; i++) {
        float v[13] = {1, 0, 0, 0, 1, 0, 0, 0, 1, (float)o[0], (float)o[1], (float)o[2], reliability};
        memcpy(&s[13 * i], v, sizeof v);
    }
}

static void test_poses(void **state)
{
    (void)state;
    enum { N = 3, ROWS = 8 };
    kin_segpose_map m;
    kin_segpose_map_theia(&m, KIN_SEGPOSE_AXES_MODEL);
    const char *label[ROWS] = {"torso_4X4", "r_uarm_4X4", "r_larm_4X4", "r_hand_4X4", "pelvis_4X4", "l_foot_4X4",
                               "l_toes_4X4", "r_uarm_4X4"};
    static float rows[ROWS][13 * N];
    const float *samples[ROWS];
    for (int r = 0; r < ROWS; r++) {
        const double o[3] = {r, 2 * r, 0.5};
        pose_row(rows[r], N, o, 1);
        samples[r] = rows[r];
    }
    double *pose[KIN_TRIAL_NSEG] = {0}, *pelvis = NULL, *heel = NULL, *toe = NULL;
    assert_int_equal(kin_trial_poses(&m, 0, N, label, samples, ROWS, pose, &pelvis, &heel, &toe), 0);
    /* Segment k is row k (the second r_uarm_4X4 row is not taken): its four points are the
     * origin and the origin plus each unit axis. */
    for (int k = 0; k < KIN_TRIAL_NSEG; k++) {
        const double o[3] = {k, 2 * k, 0.5};
        for (size_t i = 0; i < N; i++)
            for (int pt = 0; pt < 4; pt++)
                for (int c = 0; c < 3; c++)
                    assert_true(fabs(pose[k][12 * i + 3 * (size_t)pt + (size_t)c] - (o[c] + (pt == c + 1))) < 1e-6);
    }
    assert_true(pelvis[0] == 4 && pelvis[1] == 8 && pelvis[2] == 0.5);
    assert_true(heel[3 * 2] == 5 && toe[3 * 2] == 6); /* the lead (left) foot and toes' origins */
    for (int k = 0; k < KIN_TRIAL_NSEG; k++)
        free(pose[k]);
    free(pelvis);
    /* Heel and toe markers that exist stay. */
    double mine[3 * N] = {0}, *kept = mine;
    double *toe2 = NULL;
    assert_int_equal(kin_trial_poses(&m, 0, N, label, samples, ROWS, pose, &pelvis, &kept, &toe2), 0);
    assert_ptr_equal(kept, mine);
    for (int k = 0; k < KIN_TRIAL_NSEG; k++)
        free(pose[k]);
    free(pelvis);
    free(toe2);
    free(heel);
    free(toe);
    /* A missing reliability makes NaN points; a left-handed trial wants the left arm, absent here. */
    pose_row(rows[1], N, (const double[3]){1, 2, 0.5}, -1);
    heel = toe = NULL;
    assert_int_equal(kin_trial_poses(&m, 0, N, label, samples, ROWS, pose, &pelvis, &heel, &toe), 0);
    assert_true(isnan(pose[1][0]));
    for (int k = 0; k < KIN_TRIAL_NSEG; k++)
        free(pose[k]);
    free(pelvis);
    free(heel);
    free(toe);
    heel = toe = NULL;
    assert_int_equal(kin_trial_poses(&m, 1, N, label, samples, ROWS, pose, &pelvis, &heel, &toe), 1);
    assert_null(heel);
    /* No forearm row: incomplete. */
    assert_int_equal(kin_trial_poses(&m, 0, N, label, samples, 2, pose, &pelvis, &heel, &toe), 1);
}

static void test_throw_dir(void **state)
{
    (void)state;
    double d[3];
    kin_trial_throw_dir("+X", 0, d);
    assert_true(d[0] == 1 && d[1] == 0 && d[2] == 0);
    kin_trial_throw_dir("-X", 1, d);
    assert_true(d[0] == -1 && d[1] == 0 && d[2] == 0);
    kin_trial_throw_dir("+Y", 0, d);
    assert_true(d[0] == 0 && d[1] == 1 && d[2] == 0);
    kin_trial_throw_dir("+Y", 1, d); /* mirrored with the markers of a left-hander */
    assert_true(d[0] == 0 && d[1] == -1 && d[2] == 0);
    kin_trial_throw_dir("-Y", 1, d);
    assert_true(d[0] == 0 && d[1] == 1 && d[2] == 0);
    kin_trial_throw_dir("", 0, d);
    assert_true(d[0] == 1 && d[1] == 0 && d[2] == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fz_types),   cmocka_unit_test(test_fz_refusals), cmocka_unit_test(test_feet),
        cmocka_unit_test(test_poses),      cmocka_unit_test(test_throw_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
