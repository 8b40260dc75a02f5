/* dyn_fixtures.h - mechanisms shared by the dynamics tests (tests/test_lagrange.c,
 * test_newton.c, test_muscle.c, test_forward.c): an arm with anthropometrics of a
 * collegiate pitcher (numbers with entropy, not a real subject) and a uniform random
 * generator that does not depend on the C library's rand(). */
#ifndef PITCHLAB_DYN_FIXTURES_H
#define PITCHLAB_DYN_FIXTURES_H

#include <stdint.h>
#include <string.h>

#include "dyn/model.h"
#include "dyn/muscle.h"

/* xorshift64*: reproducible across platforms. */
static inline double fx_uniform(uint64_t *s, double lo, double hi)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    const uint64_t r = *s * 2685821657736338717ULL;
    return lo + (hi - lo) * (double)(r >> 11) / 9007199254740992.0;
}

/* MODEL.md 5's default law for a PCSA (cm^2) and rest length (m). */
static inline dyn_muscle_law fx_law(double pcsa, double rest)
{
    const dyn_muscle_default_in in = {pcsa, rest, 35.0, 0.5, 0.1, 10.0, 0.25, 1.8, 0.17};
    dyn_muscle_law law;
    memset(&law, 0, sizeof law);
    if (dyn_muscle_defaults(&in, &law) != DYN_MUSCLE_OK) law.k1 = -1; /* makes builds fail */
    return law;
}

/* Arm parameters: Clauser fractions (MODEL.md 4), segment sizes of a tall pitcher, and
 * (with muscles) the MODEL.md 5 attachment table and Holzbaur constants. */
static inline dyn_model_arm_param fx_arm(double body_mass, double ball_mass, int with_muscles)
{
    dyn_model_arm_param p;
    memset(&p, 0, sizeof p);
    p.body_mass = body_mass;
    p.frac_trunk = 0.5070;
    p.frac_upper = 0.0263;
    p.frac_fore = 0.0161;
    p.frac_hand = 0.0065;
    p.trunk_length = 0.4837;
    p.trunk_radius = 0.1693;
    p.upper_length = 0.3117;
    p.upper_radius = 0.0452;
    p.fore_length = 0.2691;
    p.fore_radius = 0.0347;
    p.hand_length = 0.1893;
    p.hand_radius = 0.0347;
    p.ghjc[0] = 0.0213;
    p.ghjc[1] = -0.1874;
    p.ghjc[2] = 0.4461;
    p.ball_mass = ball_mass;
    p.gravity[2] = -9.81;
    p.with_muscles = with_muscles;
    dyn_model_arm_landmarks lm = {
        .upper_length = p.upper_length,
        .rsac = {-0.0112, -0.1955, 0.4893},
        .clav = {0.0731, 0.0034, 0.4012},
        .rsaa = {-0.0396, -0.1768, 0.4905},
        .infra_origin_offset = {-0.01, 0.08, -0.05},
        .biceps_insertion = 0.02,
        .triceps_insertion = 0.02,
        .deltoid_lateral = 0.01,
        .deltoid_fraction = 0.45,
        .pec_anterior = 0.01,
        .pec_fraction = 0.15,
        .infra_insertion = {-0.018, -0.018, 0.0},
    };
    if (dyn_model_arm_attachments(&lm, &p) != DYN_MODEL_OK) p.body_mass = -1;
    p.muscle[DYN_MODEL_ARM_BICEPS].law = fx_law(8.2, 0.270);
    p.muscle[DYN_MODEL_ARM_TRICEPS].law = fx_law(40.0, 0.270);
    p.muscle[DYN_MODEL_ARM_DELTOID].law = fx_law(25.0, 0.181);
    p.muscle[DYN_MODEL_ARM_PEC_MAJOR].law = fx_law(15.9, 0.202);
    p.muscle[DYN_MODEL_ARM_INFRASPINATUS].law = fx_law(11.9, 0.140);
    return p;
}

/* A pitching-like random state: angles within a few radians, velocities up to 40 rad/s
 * (m/s for the translations), accelerations up to 600. */
static inline void fx_state(uint64_t *s, size_t n, double *q, double *qdot, double *qddot)
{
    for (size_t k = 0; k < n; k++) {
        q[k] = fx_uniform(s, -3.0, 3.0);
        qdot[k] = fx_uniform(s, -40.0, 40.0);
        qddot[k] = fx_uniform(s, -600.0, 600.0);
    }
}

/* Makes the upper arm's origin of m move (the ghjc_path option's offset rate and
 * acceleration), so that a test also covers the moving-joint terms. */
static inline void fx_moving_ghjc(dyn_model *m)
{
    const double rd[3] = {0.3, -0.2, 0.1}, rdd[3] = {-4.0, 2.5, 7.0};
    memcpy(m->body[DYN_MODEL_ARM_UPPER].offset_rate, rd, sizeof rd);
    memcpy(m->body[DYN_MODEL_ARM_UPPER].offset_accel, rdd, sizeof rdd);
}

#endif
