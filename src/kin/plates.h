/* plates.h - a pitch's force plates, from their channels to the forces under the feet
 * (MODEL.md 7; kin/lower.h gives the channel rules of each C3D plate type).  A leaf: plain
 * arrays in, arrays out.
 *
 * Of a trial's plates two things are wanted: the vertical force of the plate under the lead
 * foot, which finds foot contact (kin_trial_lead_plate picks that plate), and the lab ground
 * reaction force under each foot, for the lower-body measures (kin_trial_foot_plates picks
 * those).  kin_plates_feet does both from the plates' channels. */
#ifndef PITCHLAB_KIN_PLATES_H
#define PITCHLAB_KIN_PLATES_H

#include <stddef.h>

#define KIN_PLATES_MAX_CHANNELS 16 /* channels of a plate considered (type 3 has 8) */

/* Vertical force of one plate in its own axes, Fz by kin/lower.h's channel rules: channel Fz
 * (position 2) of types 1 and 2, the sum of fz1..fz4 (positions 4-7) of type 3, and of type
 * 4 the Fz row (row 2) of the calibration matrix times the channel vector, or channel Fz
 * alone when cal is NULL or kin_lower_cal_columns finds no row length.  chan[c] (c < n_chan)
 * points at n[c] samples, NULL for a channel that could not be read; only the channels the
 * sum weighs (at most the first 8) are read, and they must all be there with one length, which
 * *n_fz gets; fz needs room for it.  Returns KIN_LOWER_OK, ETYPE for another type or too few
 * channels (types 1, 2: 3, type 3: 8, type 4: 6), EARG for a weighed channel missing or of
 * another length, EEMPTY when the calibration row weighs no channel. */
int kin_plates_fz(int type, const double *const *chan, const size_t *n, size_t n_chan, const double *cal,
                  size_t n_cal, double *fz, size_t *n_fz) __attribute__((warn_unused_result));

/* One plate as the database holds it: its C3D type, its channels' samples (N, N m; NULL for
 * a channel that could not be read), calibration matrix (n_cal entries or NULL) and corners
 * (4 x 3, lab, or NULL when not 12 numbers). */
typedef struct kin_plates_plate {
    int type;
    size_t n_chan;
    const double *chan[KIN_PLATES_MAX_CHANNELS];
    size_t n[KIN_PLATES_MAX_CHANNELS];
    const double *cal;
    size_t n_cal;
    const double *corners;
} kin_plates_plate;

/* The forces under the feet (owned; kin_plates_result_free). */
typedef struct kin_plates_result {
    double *fz;          /* the lead-foot plate's vertical force (n_fz samples), or NULL */
    size_t n_fz;
    double *grf[2];      /* lab ground reaction force under the lead [0] and rear [1] feet, n_grf x 3, or NULL */
    size_t n_grf;        /* the lead's length (the rear has the same) */
    int grf_plate[2];    /* the plates they come from (index into the plates given), -1 for none */
} kin_plates_result;

/* Of nplates plates: with with_fz the lead-foot plate's vertical force (kin_plates_fz of each
 * plate, kin_trial_lead_plate with threshold in N), and the lab ground reaction force under
 * each foot (kin_lower_plate_grf of each plate whose channels are all there with one length
 * and whose corners are given, kin_trial_foot_plates with threshold).  A plate that gives no
 * force takes no part.  Returns 0 with *r filled (zeroed first), -1 when out of memory (r
 * empty). */
int kin_plates_feet(const kin_plates_plate *plates, size_t nplates, int with_fz, double threshold,
                    kin_plates_result *r) __attribute__((warn_unused_result));

/* Frees the arrays of r (not r); NULL is accepted. */
void kin_plates_result_free(kin_plates_result *r);

#endif
