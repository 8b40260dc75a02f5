/* kin_testutil.h - a double-precision closeness check for the src/kin signal tests.
 *
 * cmocka 1.1's assert_float_equal converts its arguments to float, so a tolerance below
 * about 1e-7 relative would pass by rounding alone; KT_NEAR compares doubles and fails on
 * NaN. */
#ifndef PITCHLAB_KIN_TESTUTIL_H
#define PITCHLAB_KIN_TESTUTIL_H
#include <math.h>

#define KT_NEAR(a, b, tol)                                                                 \
    do {                                                                                   \
        double kt_a_ = (a), kt_b_ = (b), kt_t_ = (tol);                                    \
        if (!(fabs(kt_a_ - kt_b_) <= kt_t_))                                               \
            fail_msg("%s = %.17g, expected %s = %.17g within %.3g", #a, kt_a_, #b, kt_b_, \
                     kt_t_);                                                               \
    } while (0)

#endif
