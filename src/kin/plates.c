/* plates.c - a pitch's force plates to the forces under the feet (plates.h). */
#include <stdlib.h>
#include <string.h>

#include "kin/lower.h"
#include "kin/plates.h"
#include "kin/trial.h"

#define FZ_CHANNELS 8 /* the channels a vertical force can weigh (type 3's fz4 is the 8th) */

int kin_plates_fz(int type, const double *const *chan, const size_t *n, size_t n_chan, const double *cal,
                  size_t n_cal, double *fz, size_t *n_fz)
{
    double w[FZ_CHANNELS] = {0};
    if ((type == 1 || type == 2) && n_chan >= 3) {
        w[2] = 1;
    } else if (type == 3 && n_chan >= 8) {
        w[4] = w[5] = w[6] = w[7] = 1;
    } else if (type == 4 && n_chan >= 6) {
        w[2] = 1;
        /* The Fz row of the matrix, whose rows C3D pads to the file's largest plate. */
        size_t cols = cal ? kin_lower_cal_columns(n_cal, n_chan) : 0;
        for (size_t c = 0; cols && c < n_chan && c < FZ_CHANNELS; c++)
            w[c] = cal[2 * cols + c];
    } else {
        return KIN_LOWER_ETYPE;
    }
    size_t len = 0;
    int any = 0;
    for (size_t c = 0; c < n_chan && c < FZ_CHANNELS; c++) {
        if (w[c] == 0)
            continue;
        if (!chan[c] || (any && n[c] != len))
            return KIN_LOWER_EARG;
        if (!any) {
            any = 1;
            len = n[c];
            memset(fz, 0, len * sizeof *fz);
        }
        for (size_t k = 0; k < len; k++)
            fz[k] += w[c] * chan[c][k];
    }
    if (!any)
        return KIN_LOWER_EEMPTY;
    *n_fz = len;
    return KIN_LOWER_OK;
}

void kin_plates_result_free(kin_plates_result *r)
{
    if (!r)
        return;
    free(r->fz);
    free(r->grf[0]);
    free(r->grf[1]);
    memset(r, 0, sizeof *r);
    r->grf_plate[0] = r->grf_plate[1] = -1;
}

/* The longest channel of plate p (0 when it has none readable). */
static size_t longest(const kin_plates_plate *p)
{
    size_t m = 0;
    for (size_t c = 0; c < p->n_chan; c++)
        if (p->chan[c] && p->n[c] > m)
            m = p->n[c];
    return m;
}

int kin_plates_feet(const kin_plates_plate *plates, size_t nplates, int with_fz, double threshold,
                    kin_plates_result *r)
{
    memset(r, 0, sizeof *r);
    r->grf_plate[0] = r->grf_plate[1] = -1;
    double **fz = calloc(nplates ? nplates : 1, sizeof *fz), **grf = calloc(nplates ? nplates : 1, sizeof *grf);
    size_t *nfz = calloc(nplates ? nplates : 1, sizeof *nfz), *ngrf = calloc(nplates ? nplates : 1, sizeof *ngrf);
    int rc = fz && grf && nfz && ngrf ? 0 : -1;
    for (size_t k = 0; !rc && k < nplates; k++) {
        const kin_plates_plate *p = &plates[k];
        size_t m = longest(p);
        if (with_fz && m) {
            if (!(fz[k] = malloc(m * sizeof **fz)))
                rc = -1;
            else if (kin_plates_fz(p->type, p->chan, p->n, p->n_chan, p->cal, p->n_cal, fz[k], &nfz[k]) != KIN_LOWER_OK) {
                free(fz[k]);
                fz[k] = NULL;
            }
        }
        int whole = p->corners && p->n_chan > 0 && m > 0;
        for (size_t c = 0; whole && c < p->n_chan; c++)
            whole = p->chan[c] && p->n[c] == p->n[0];
        if (!rc && whole) {
            if (!(grf[k] = malloc(m * 3 * sizeof **grf)))
                rc = -1;
            else if (kin_lower_plate_grf(p->type, p->chan, p->n_chan, m, p->cal, p->n_cal, p->corners, grf[k]) ==
                     KIN_LOWER_OK)
                ngrf[k] = m;
            else {
                free(grf[k]);
                grf[k] = NULL;
            }
        }
    }
    if (!rc && with_fz) {
        int lead = kin_trial_lead_plate((const double *const *)fz, nfz, nplates, threshold);
        if (lead >= 0) {
            r->fz = fz[lead];
            r->n_fz = nfz[lead];
            fz[lead] = NULL;
        }
    }
    if (!rc) {
        int pick[2];
        kin_trial_foot_plates((const double *const *)grf, ngrf, nplates, threshold, pick);
        for (int f = 0; f < 2; f++)
            if (pick[f] >= 0) {
                r->grf[f] = grf[pick[f]];
                r->grf_plate[f] = pick[f];
                grf[pick[f]] = NULL;
            }
        if (pick[0] >= 0)
            r->n_grf = ngrf[pick[0]];
    }
    for (size_t k = 0; k < nplates && fz && grf; k++) {
        free(fz[k]);
        free(grf[k]);
    }
    free(fz);
    free(grf);
    free(nfz);
    free(ngrf);
    return rc;
}
