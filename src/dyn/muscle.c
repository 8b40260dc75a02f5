/* muscle.c - springs, dashpot and Hill force-velocity factor of a muscle element
 * (MODEL.md 5).  See muscle.h for the contracts. */
#include "dyn/muscle.h"

#include <math.h>

static const char *const muscle_messages[DYN_MUSCLE_NSTATUS] = {
    [DYN_MUSCLE_OK] = "success",
    [DYN_MUSCLE_EINVAL] = "muscle: NULL pointer or non-finite input",
    [DYN_MUSCLE_ERANGE] = "muscle: constant outside its physical range",
};

const char *dyn_muscle_strerror(int status)
{
    if (status < 0 || status >= DYN_MUSCLE_NSTATUS) return "muscle: unknown status";
    return muscle_messages[status];
}

int dyn_muscle_defaults(const dyn_muscle_default_in *in, dyn_muscle_law *out)
{
    if (!in || !out) return DYN_MUSCLE_EINVAL;
    const double v[] = {in->pcsa_cm2,        in->rest_length, in->sigma_n_cm2,
                        in->passive_strain,  in->active_strain, in->vmax_rest_per_s,
                        in->hill_short,      in->hill_len_max,  in->hill_len};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(v[i])) return DYN_MUSCLE_EINVAL;
    if (in->pcsa_cm2 < 0 || in->sigma_n_cm2 < 0 || in->rest_length <= 0 ||
        in->passive_strain <= 0 || in->active_strain <= 0 || in->vmax_rest_per_s <= 0 ||
        in->hill_short <= 0 || in->hill_len_max < 1 || in->hill_len <= 0)
        return DYN_MUSCLE_ERANGE;
    const double fmax = in->sigma_n_cm2 * in->pcsa_cm2;
    dyn_muscle_law law;
    law.e1 = law.e2 = in->rest_length;
    law.k1 = fmax / (in->passive_strain * in->rest_length);
    law.k2 = fmax / (in->active_strain * in->rest_length);
    law.vmax = in->vmax_rest_per_s * in->rest_length;
    law.mu = fmax / law.vmax;
    law.hill = 1;
    law.hill_short = in->hill_short;
    law.hill_len_max = in->hill_len_max;
    law.hill_len = in->hill_len;
    *out = law;
    return DYN_MUSCLE_OK;
}

int dyn_muscle_check(const dyn_muscle_law *law)
{
    if (!law) return DYN_MUSCLE_EINVAL;
    const double v[] = {law->k1, law->e1, law->k2, law->e2, law->mu};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        if (!isfinite(v[i])) return DYN_MUSCLE_EINVAL;
        if (v[i] < 0) return DYN_MUSCLE_ERANGE;
    }
    if (law->hill) {
        if (!isfinite(law->vmax) || !isfinite(law->hill_short) ||
            !isfinite(law->hill_len_max) || !isfinite(law->hill_len))
            return DYN_MUSCLE_EINVAL;
        if (law->vmax <= 0 || law->hill_short <= 0 || law->hill_len_max < 1 ||
            law->hill_len <= 0)
            return DYN_MUSCLE_ERANGE;
    }
    return DYN_MUSCLE_OK;
}

double dyn_muscle_alpha(const dyn_muscle_law *law, double ldot)
{
    if (!law->hill) return 1.0;
    const double vr = fabs(ldot) / law->vmax;
    if (ldot < 0) return vr <= 1.0 ? (1.0 - vr) / (1.0 + vr / law->hill_short) : 0.0;
    return law->hill_len_max - (law->hill_len_max - 1.0) / (1.0 + vr / law->hill_len);
}

double dyn_muscle_tension(const dyn_muscle_law *law, double l, double ldot, double *spring,
                          double *damper)
{
    const double fs = law->k1 * (l - law->e1) + law->k2 * (l - law->e2);
    const double fd = dyn_muscle_alpha(law, ldot) * law->mu * ldot;
    if (spring) *spring = fs;
    if (damper) *damper = fd;
    return fs + fd;
}

double dyn_muscle_energy(const dyn_muscle_law *law, double l)
{
    const double a = l - law->e1, b = l - law->e2;
    return 0.5 * law->k1 * a * a + 0.5 * law->k2 * b * b;
}
