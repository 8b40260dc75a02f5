/* emg.c - EMG envelope, normalisation, Marras-type moment and agreement (MODEL.md 8).
 * See emg.h for the rules. */
#include "sim/emg.h"

#include <math.h>
#include <stdlib.h>

static const char *const emg_messages[SIM_EMG_NSTATUS] = {
    [SIM_EMG_OK] = "success",
    [SIM_EMG_EINVAL] = "emg: NULL pointer, empty series or non-finite parameter",
    [SIM_EMG_EWINDOW] = "emg: RMS window empty or longer than the trial",
    [SIM_EMG_ESHORT] = "emg: fewer analog samples than the frames need",
    [SIM_EMG_ERANGE] = "emg: parameter outside its range",
    [SIM_EMG_EEMPTY] = "emg: no finite sample",
    [SIM_EMG_EDEGENERATE] = "emg: correlation undefined (fewer than 2 pairs or a constant series)",
    [SIM_EMG_ENOMEM] = "emg: out of memory",
};

const char *sim_emg_strerror(int status)
{
    if (status < 0 || status >= SIM_EMG_NSTATUS) return "emg: unknown status";
    return emg_messages[status];
}

int sim_emg_volts(const double *raw, size_t n, double offset, double scale, double gen_scale,
              double *out)
{
    if (!raw || !out || !n || !isfinite(offset) || !isfinite(scale) || !isfinite(gen_scale))
        return SIM_EMG_EINVAL;
    for (size_t i = 0; i < n; i++) out[i] = (raw[i] - offset) * scale * gen_scale;
    return SIM_EMG_OK;
}

int sim_emg_rectify(const double *in, size_t n, double *out)
{
    if (!in || !out || !n) return SIM_EMG_EINVAL;
    for (size_t i = 0; i < n; i++) out[i] = fabs(in[i]);
    return SIM_EMG_OK;
}

int sim_emg_moving_rms(const double *in, size_t n, size_t window, double *out)
{
    if (!in || !out || !n) return SIM_EMG_EINVAL;
    if (window == 0 || window > n) return SIM_EMG_EWINDOW;
    const size_t half = window / 2;
    /* Each window summed afresh: O(n w) with w ~ 30 is cheap, and a running difference
     * would carry a large spike's rounding into the quiet samples after it. */
    for (size_t k = 0; k < n; k++) {
        const size_t a = k >= half ? k - half : 0;
        size_t b = k + window - half; /* one past the last */
        if (b > n) b = n;
        double sum = 0;
        size_t cnt = 0;
        for (size_t j = a; j < b; j++)
            if (isfinite(in[j])) {
                sum += in[j] * in[j];
                cnt++;
            }
        out[k] = cnt ? sqrt(sum / (double)cnt) : NAN;
    }
    return SIM_EMG_OK;
}

int sim_emg_resample(const double *in, size_t nanalog, size_t spf, size_t nframe, double *out)
{
    if (!in || !out || !spf || !nframe) return SIM_EMG_EINVAL;
    if (nframe > nanalog / spf) return SIM_EMG_ESHORT;
    for (size_t f = 0; f < nframe; f++) {
        double s = 0;
        size_t c = 0;
        for (size_t j = 0; j < spf; j++) {
            const double v = in[f * spf + j];
            if (isfinite(v)) {
                s += v;
                c++;
            }
        }
        out[f] = c ? s / (double)c : NAN;
    }
    return SIM_EMG_OK;
}

int sim_emg_max(const double *in, size_t n, double *max)
{
    if (!in || !max || !n) return SIM_EMG_EINVAL;
    double m = -INFINITY;
    int any = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(in[i]) && (!any || in[i] > m)) {
            m = in[i];
            any = 1;
        }
    if (!any) return SIM_EMG_EEMPTY;
    *max = m;
    return SIM_EMG_OK;
}

int sim_emg_normalise(const double *in, size_t n, double mvc_max, double *out)
{
    if (!in || !out || !n) return SIM_EMG_EINVAL;
    if (!(mvc_max > 0) || !isfinite(mvc_max)) return SIM_EMG_ERANGE;
    for (size_t i = 0; i < n; i++) out[i] = in[i] / mvc_max;
    return SIM_EMG_OK;
}

int sim_emg_envelope(const double *raw, size_t nanalog, double offset, double scale,
                 double gen_scale, size_t window, size_t spf, size_t nframe, double *out)
{
    if (!raw || !out || !nanalog) return SIM_EMG_EINVAL;
    if (window == 0 || window > nanalog) return SIM_EMG_EWINDOW;
    if (!spf || !nframe) return SIM_EMG_EINVAL;
    if (nframe > nanalog / spf) return SIM_EMG_ESHORT;
    double *a = malloc(2 * nanalog * sizeof *a);
    if (!a) return SIM_EMG_ENOMEM;
    double *b = a + nanalog;
    int rc = sim_emg_volts(raw, nanalog, offset, scale, gen_scale, a);
    if (!rc) rc = sim_emg_rectify(a, nanalog, a);
    if (!rc) rc = sim_emg_moving_rms(a, nanalog, window, b);
    if (!rc) rc = sim_emg_resample(b, nanalog, spf, nframe, out);
    free(a);
    return rc;
}

static int param_ok(const sim_emg_moment_param *p)
{
    const double v[] = {p->gain, p->pcsa_cm2, p->rest_length, p->gamma,
                        p->vmax, p->c_short,  p->c_max,       p->c_len};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(v[i])) return SIM_EMG_EINVAL;
    if (p->gain < 0 || p->pcsa_cm2 < 0 || p->rest_length <= 0 || p->gamma <= 0 ||
        p->vmax <= 0 || p->c_short <= 0 || p->c_max < 1 || p->c_len <= 0)
        return SIM_EMG_ERANGE;
    return SIM_EMG_OK;
}

double sim_emg_f_length(const sim_emg_moment_param *p, double l)
{
    const double x = l / p->rest_length - 1.0;
    return exp(-x * x / p->gamma);
}

double sim_emg_f_velocity(const sim_emg_moment_param *p, double ldot)
{
    const double v = fabs(ldot) / p->vmax;
    if (ldot < 0) return v <= 1.0 ? (1.0 - v) / (1.0 + v / p->c_short) : 0.0;
    return p->c_max - (p->c_max - 1.0) / (1.0 + v / p->c_len);
}

int sim_emg_moment(const sim_emg_moment_param *p, double a, double l, double ldot, double moment_arm,
               double *q, double *force)
{
    if (!p || !q) return SIM_EMG_EINVAL;
    int rc = param_ok(p);
    if (rc) return rc;
    if (!isfinite(l) || !isfinite(ldot) || !isfinite(moment_arm)) return SIM_EMG_EINVAL;
    if (l <= 0 || a < 0) return SIM_EMG_ERANGE;
    const double f = a * p->gain * p->pcsa_cm2 * sim_emg_f_length(p, l) * sim_emg_f_velocity(p, ldot);
    if (force) *force = f;
    *q = -f * moment_arm;
    return SIM_EMG_OK;
}

int sim_emg_pearson(const double *x, const double *y, size_t n, double *r, size_t *npair)
{
    if (!x || !y || !r) return SIM_EMG_EINVAL;
    *r = NAN;
    double mx = 0, my = 0;
    size_t c = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            mx += x[i];
            my += y[i];
            c++;
        }
    if (npair) *npair = c;
    if (c < 2) return SIM_EMG_EDEGENERATE;
    mx /= (double)c;
    my /= (double)c;
    double sxy = 0, sxx = 0, syy = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            sxy += (x[i] - mx) * (y[i] - my);
            sxx += (x[i] - mx) * (x[i] - mx);
            syy += (y[i] - my) * (y[i] - my);
        }
    if (!(sxx > 0) || !(syy > 0)) return SIM_EMG_EDEGENERATE;
    *r = sxy / sqrt(sxx * syy);
    return SIM_EMG_OK;
}
