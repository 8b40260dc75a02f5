/* vec3.h - the 3-vector products the kinematics leaves share (lab or segment axes, any unit). */
#ifndef PITCHLAB_KIN_VEC3_H
#define PITCHLAB_KIN_VEC3_H

static inline double kin_vec3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* c = a x b (c may not alias a or b). */
static inline void kin_vec3_cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

#endif
