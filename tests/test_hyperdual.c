/* test_hyperdual.c - the automatic-differentiation types of src/dyn/hyperdual.h against
 * derivatives worked by hand, including the d/dt(d/dqdot) part Lagrange's equation needs
 * and results that alias their operands. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>

#include "dyn/hyperdual.h"

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("got %.17g want %.17g (diff %.3g > %.3g)\n", got, want, fabs(got - want),
                    tol);
        fail();
    }
}

/* State of a 3-coordinate system. */
static const double Q[3] = {0.731, -1.218, 2.047};
static const double QD[3] = {-3.17, 0.452, 1.886};
static const double QDD[3] = {12.9, -7.31, 0.644};

/* f(q) = sin(q0) q1^2 + sqrt(q0^2 + q2 + 3), a function of q alone. */
static void test_q_type(void **state)
{
    (void)state;
    dyn_hyperdual_q q0, q1, q2, s, c, a, b, f, three;
    dyn_hyperdual_q_coord(&q0, 0, Q[0], QD[0]);
    dyn_hyperdual_q_coord(&q1, 1, Q[1], QD[1]);
    dyn_hyperdual_q_coord(&q2, 2, Q[2], QD[2]);
    dyn_hyperdual_q_sincos(&s, &c, &q0);
    dyn_hyperdual_q_mul(&a, &q1, &q1);
    dyn_hyperdual_q_mul(&a, &s, &a); /* aliasing the result with an operand */
    dyn_hyperdual_q_mul(&b, &q0, &q0);
    dyn_hyperdual_q_add(&b, &b, &q2);
    dyn_hyperdual_q_const(&three, 3.0);
    dyn_hyperdual_q_add(&b, &b, &three);
    dyn_hyperdual_q_sqrt(&b, &b);
    dyn_hyperdual_q_add(&f, &a, &b);

    const double r = sqrt(Q[0] * Q[0] + Q[2] + 3);
    const double want = sin(Q[0]) * Q[1] * Q[1] + r;
    const double d0 = cos(Q[0]) * Q[1] * Q[1] + Q[0] / r;
    const double d1 = 2 * sin(Q[0]) * Q[1];
    const double d2 = 0.5 / r;
    assert_close(f.v, want, 1e-15);
    assert_close(f.q[0], d0, 1e-15);
    assert_close(f.q[1], d1, 1e-15);
    assert_close(f.q[2], d2, 1e-15);
    assert_close(f.t, d0 * QD[0] + d1 * QD[1] + d2 * QD[2], 1e-14);
    for (size_t k = 3; k < DYN_HYPERDUAL_N; k++) assert_close(f.q[k], 0.0, 0.0);
    assert_close(c.v, cos(Q[0]), 0.0);
    assert_close(c.q[0], -sin(Q[0]), 0.0);

    /* mul2 = a b + c d; sub; scale; axpy. */
    dyn_hyperdual_q m2, p1, p2, diff, sc, ax;
    dyn_hyperdual_q_mul2(&m2, &s, &q1, &c, &q2);
    dyn_hyperdual_q_mul(&p1, &s, &q1);
    dyn_hyperdual_q_mul(&p2, &c, &q2);
    dyn_hyperdual_q_add(&p1, &p1, &p2);
    assert_close(m2.v, p1.v, 1e-15);
    assert_close(m2.t, p1.t, 1e-15);
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) assert_close(m2.q[k], p1.q[k], 1e-15);
    dyn_hyperdual_q_sub(&diff, &q0, &q1);
    assert_close(diff.q[0], 1.0, 0.0);
    assert_close(diff.q[1], -1.0, 0.0);
    assert_close(diff.t, QD[0] - QD[1], 0.0);
    dyn_hyperdual_q_scale(&sc, -2.5, &q2);
    assert_close(sc.v, -2.5 * Q[2], 0.0);
    assert_close(sc.q[2], -2.5, 0.0);
    dyn_hyperdual_q_axpy(&ax, &q0, 4.0, &q1);
    assert_close(ax.v, Q[0] + 4 * Q[1], 1e-15);
    assert_close(ax.q[1], 4.0, 0.0);
    assert_close(ax.t, QD[0] + 4 * QD[1], 1e-15);
}

/* L(q, qdot) = qdot0^2 sin(q1) + q0 qdot1 + cos(q2) qdot2 qdot0: every part by hand. */
static void test_x_type(void **state)
{
    (void)state;
    dyn_hyperdual_q q0, q1, q2, s1, c1, s2, c2;
    dyn_hyperdual_q_coord(&q0, 0, Q[0], QD[0]);
    dyn_hyperdual_q_coord(&q1, 1, Q[1], QD[1]);
    dyn_hyperdual_q_coord(&q2, 2, Q[2], QD[2]);
    dyn_hyperdual_q_sincos(&s1, &c1, &q1);
    dyn_hyperdual_q_sincos(&s2, &c2, &q2);
    dyn_hyperdual_x u0, u1, u2, t1, t2, t3, L;
    dyn_hyperdual_x_rate(&u0, 0, QD[0], QDD[0]);
    dyn_hyperdual_x_rate(&u1, 1, QD[1], QDD[1]);
    dyn_hyperdual_x_rate(&u2, 2, QD[2], QDD[2]);
    dyn_hyperdual_x_mul(&t1, &u0, &u0);
    dyn_hyperdual_x_mul_q(&t1, &s1, &t1);
    dyn_hyperdual_x_mul_q(&t2, &q0, &u1);
    dyn_hyperdual_x_mul(&t3, &u2, &u0);
    dyn_hyperdual_x_mul_q(&t3, &c2, &t3);
    dyn_hyperdual_x_add(&L, &t1, &t2);
    dyn_hyperdual_x_add(&L, &L, &t3);

    const double a = QD[0], b = QD[1], c = QD[2];
    assert_close(L.v, a * a * sin(Q[1]) + Q[0] * b + cos(Q[2]) * c * a, 1e-14);
    /* dL/dq */
    assert_close(L.q[0], b, 1e-15);
    assert_close(L.q[1], a * a * cos(Q[1]), 1e-14);
    assert_close(L.q[2], -sin(Q[2]) * c * a, 1e-14);
    /* dL/dqdot */
    assert_close(L.d[0], 2 * a * sin(Q[1]) + cos(Q[2]) * c, 1e-14);
    assert_close(L.d[1], Q[0], 1e-15);
    assert_close(L.d[2], cos(Q[2]) * a, 1e-15);
    /* d/dt dL/dqdot */
    assert_close(L.dt[0], 2 * QDD[0] * sin(Q[1]) + 2 * a * cos(Q[1]) * b -
                              sin(Q[2]) * QD[2] * c + cos(Q[2]) * QDD[2], 1e-13);
    assert_close(L.dt[1], QD[0], 1e-15);
    assert_close(L.dt[2], -sin(Q[2]) * QD[2] * a + cos(Q[2]) * QDD[0], 1e-13);
    /* dL/dt along the motion */
    const double want_t = 2 * a * QDD[0] * sin(Q[1]) + a * a * cos(Q[1]) * QD[1] + QD[0] * b +
                          Q[0] * QDD[1] - sin(Q[2]) * QD[2] * c * a +
                          cos(Q[2]) * (QDD[2] * a + c * QDD[0]);
    assert_close(L.t, want_t, 1e-12);
}

static void test_x_helpers(void **state)
{
    (void)state;
    dyn_hyperdual_q q0, s, c;
    dyn_hyperdual_q_coord(&q0, 0, Q[0], QD[0]);
    dyn_hyperdual_q_sincos(&s, &c, &q0);
    dyn_hyperdual_x u0, u1, w, x, sq, r;
    dyn_hyperdual_x_rate(&u0, 0, QD[0], QDD[0]);
    dyn_hyperdual_x_rate(&u1, 1, QD[1], QDD[1]);
    /* mul2_q = s u0 + c u1, also written into one of its operands. */
    dyn_hyperdual_x_mul2_q(&w, &s, &u0, &c, &u1);
    x = u1;
    dyn_hyperdual_x_mul2_q(&x, &s, &u0, &c, &x);
    assert_close(w.v, sin(Q[0]) * QD[0] + cos(Q[0]) * QD[1], 1e-15);
    assert_close(w.d[0], sin(Q[0]), 0.0);
    assert_close(w.d[1], cos(Q[0]), 0.0);
    assert_close(w.q[0], cos(Q[0]) * QD[0] - sin(Q[0]) * QD[1], 1e-15);
    assert_close(w.dt[0], cos(Q[0]) * QD[0], 1e-15);
    assert_close(w.dt[1], -sin(Q[0]) * QD[0], 1e-15);
    assert_close(x.v, w.v, 0.0);
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        assert_close(x.q[k], w.q[k], 0.0);
        assert_close(x.d[k], w.d[k], 0.0);
        assert_close(x.dt[k], w.dt[k], 0.0);
    }
    /* add_sq: r += s a^2 equals a separate multiply and axpy. */
    dyn_hyperdual_x_const(&r, 0.25);
    dyn_hyperdual_x_add_sq(&r, 1.7, &w);
    dyn_hyperdual_x_mul(&sq, &w, &w);
    dyn_hyperdual_x acc;
    dyn_hyperdual_x_const(&acc, 0.25);
    dyn_hyperdual_x_axpy(&acc, &acc, 1.7, &sq);
    assert_close(r.v, acc.v, 1e-15);
    assert_close(r.t, acc.t, 1e-14);
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        assert_close(r.q[k], acc.q[k], 1e-14);
        assert_close(r.d[k], acc.d[k], 1e-14);
        assert_close(r.dt[k], acc.dt[k], 1e-14);
    }
    /* from_q, add_q, scale, add_rate. */
    dyn_hyperdual_x fq, aq, scx;
    dyn_hyperdual_x_from_q(&fq, &s);
    assert_close(fq.v, sin(Q[0]), 0.0);
    assert_close(fq.q[0], cos(Q[0]), 0.0);
    assert_close(fq.d[0], 0.0, 0.0);
    dyn_hyperdual_x_add_q(&aq, &u0, &s);
    assert_close(aq.v, QD[0] + sin(Q[0]), 1e-15);
    assert_close(aq.d[0], 1.0, 0.0);
    assert_close(aq.q[0], cos(Q[0]), 0.0);
    dyn_hyperdual_x_scale(&scx, -3.0, &aq);
    assert_close(scx.d[0], -3.0, 0.0);
    assert_close(scx.t, -3.0 * (QDD[0] + cos(Q[0]) * QD[0]), 1e-14);
    dyn_hyperdual_x_add_rate(&scx, 2, 0.5, QD[2], QDD[2]);
    assert_close(scx.d[2], 0.5, 0.0);
    assert_close(scx.t, -3.0 * (QDD[0] + cos(Q[0]) * QD[0]) + 0.5 * QDD[2], 1e-14);
}

/* The in-place pair rotations equal the two-product sums they replace. */
static void test_rotate(void **state)
{
    (void)state;
    dyn_hyperdual_q q0, q2, s, c;
    dyn_hyperdual_q_coord(&q0, 0, Q[0], QD[0]);
    dyn_hyperdual_q_coord(&q2, 2, Q[2], QD[2]);
    dyn_hyperdual_q_sincos(&s, &c, &q0);
    dyn_hyperdual_q ms;
    dyn_hyperdual_q_scale(&ms, -1.0, &s);

    dyn_hyperdual_q x = q2, y = q0, wx, wy;
    dyn_hyperdual_q_mul2(&wx, &c, &x, &s, &y);
    dyn_hyperdual_q_mul2(&wy, &ms, &x, &c, &y);
    dyn_hyperdual_q_rotate(&x, &y, &c, &s);
    assert_close(x.v, wx.v, 1e-15);
    assert_close(y.v, wy.v, 1e-15);
    assert_close(x.t, wx.t, 1e-14);
    assert_close(y.t, wy.t, 1e-14);
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        assert_close(x.q[k], wx.q[k], 1e-15);
        assert_close(y.q[k], wy.q[k], 1e-15);
    }
    /* By hand for one entry: x = cos(q0) q2 + sin(q0) q0, dx/dq0 = -sin q0 q2 + cos q0 q0 + sin q0. */
    assert_close(x.q[0], -sin(Q[0]) * Q[2] + cos(Q[0]) * Q[0] + sin(Q[0]), 1e-15);

    dyn_hyperdual_x u0, u1, a, b, ra, rb;
    dyn_hyperdual_x_rate(&u0, 0, QD[0], QDD[0]);
    dyn_hyperdual_x_rate(&u1, 1, QD[1], QDD[1]);
    dyn_hyperdual_x_mul_q(&a, &q2, &u0); /* a function of both q and qdot */
    dyn_hyperdual_x_mul_q(&b, &s, &u1);
    dyn_hyperdual_x_mul2_q(&ra, &c, &a, &s, &b);
    dyn_hyperdual_x_mul2_q(&rb, &ms, &a, &c, &b);
    dyn_hyperdual_x_rotate(&a, &b, &c, &s);
    assert_close(a.v, ra.v, 1e-15);
    assert_close(b.v, rb.v, 1e-15);
    assert_close(a.t, ra.t, 1e-13);
    assert_close(b.t, rb.t, 1e-13);
    for (size_t k = 0; k < DYN_HYPERDUAL_N; k++) {
        assert_close(a.q[k], ra.q[k], 1e-14);
        assert_close(b.q[k], rb.q[k], 1e-14);
        assert_close(a.d[k], ra.d[k], 1e-15);
        assert_close(b.d[k], rb.d[k], 1e-15);
        assert_close(a.dt[k], ra.dt[k], 1e-14);
        assert_close(b.dt[k], rb.dt[k], 1e-14);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_q_type),
        cmocka_unit_test(test_x_type),
        cmocka_unit_test(test_x_helpers),
        cmocka_unit_test(test_rotate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
