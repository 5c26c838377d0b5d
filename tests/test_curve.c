/*
 * test_curve.c - keyframe curves (scene/curve.h) against values worked out by hand: linear and
 * monotone-cubic evaluation, the holds before the first and after the last key, C1 at the keys,
 * no overshoot, and the analytic extrema of a Hermite segment with given tangents.
 */
#include <math.h>
#include <stdio.h>

#include "check.h"
#include "scene/curve.h"

static void test_linear(void)
{
    const double t[] = {0, 2, 3}, v[] = {0, 10, 4};
    umb_curve c;
    CHECK(umb_curve_init(&c, t, v, 3, UMB_CURVE_LINEAR) == 0);
    CHECK_NEAR(umb_curve_eval(&c, 1.0), 5.0, 0);
    CHECK_NEAR(umb_curve_eval(&c, 2.5), 7.0, 0);
    CHECK_NEAR(umb_curve_eval(&c, -5.0), 0.0, 0);   /* held before the first key */
    CHECK_NEAR(umb_curve_eval(&c, 9.0), 4.0, 0);    /* and after the last */
    CHECK_NEAR(umb_curve_eval(&c, 2.0), 10.0, 0);   /* exactly at a key */
    umb_curve_extent e;
    umb_curve_range(&c, &e);
    CHECK(e.lo == 0.0 && e.hi == 10.0 && e.k_hi == 1 && e.t_hi == 2.0);
    umb_curve_free(&c);
    /* one key: a constant */
    const double t1[] = {4}, v1[] = {7};
    CHECK(umb_curve_init(&c, t1, v1, 1, UMB_CURVE_SMOOTH) == 0);
    CHECK(umb_curve_eval(&c, -1) == 7 && umb_curve_eval(&c, 4) == 7 && umb_curve_eval(&c, 9) == 7);
    umb_curve_free(&c);
}

/* Keys (0,0), (1,1), (2,3): secants 1 and 2 over equal steps, so the Fritsch-Butland tangent at
 * the middle key is 6 / (3/1 + 3/2) = 4/3, the ends 0. At s = 1/2 the Hermite basis is
 * (1/2, 1/8, 1/2, -1/8): segment 0 gives 1/2 - (1/8)(4/3) = 1/3, segment 1 gives
 * 1/2 + (1/8)(4/3) + 3/2 = 13/6. */
static void test_smooth_values(void)
{
    const double t[] = {0, 1, 2}, v[] = {0, 1, 3};
    umb_curve c;
    CHECK(umb_curve_init(&c, t, v, 3, UMB_CURVE_SMOOTH) == 0);
    CHECK_NEAR(c.m[1], 4.0 / 3.0, 1e-15);
    CHECK(c.m[0] == 0.0 && c.m[2] == 0.0);
    CHECK_NEAR(umb_curve_eval(&c, 0.5), 1.0 / 3.0, 1e-15);
    CHECK_NEAR(umb_curve_eval(&c, 1.5), 13.0 / 6.0, 1e-15);
    /* C1: the one-sided slopes at the middle key agree with m[1], and are 0 into the holds */
    const double h = 1e-6;
    CHECK_NEAR((umb_curve_eval(&c, 1.0) - umb_curve_eval(&c, 1.0 - h)) / h, 4.0 / 3.0, 1e-5);
    CHECK_NEAR((umb_curve_eval(&c, 1.0 + h) - umb_curve_eval(&c, 1.0)) / h, 4.0 / 3.0, 1e-5);
    CHECK_NEAR((umb_curve_eval(&c, 2.0) - umb_curve_eval(&c, 2.0 - h)) / h, 0.0, 1e-5);
    CHECK_NEAR((umb_curve_eval(&c, h) - umb_curve_eval(&c, 0.0)) / h, 0.0, 1e-5);
    umb_curve_free(&c);
}

/* A peak key gets tangent 0 (the secants change sign), and no segment leaves the interval of
 * its two keys: the curve's range is the keys' range, e.g. inclination keys 0, 180, 0 never
 * leave [0, 180] (a Catmull-Rom spline through 0, 0, 180, 180 would dip below 0). */
static void test_no_overshoot(void)
{
    const double t[] = {0, 1, 1.5, 4, 4.1, 9}, v[] = {0, 0, 180, 180, 20, 0};
    umb_curve c;
    CHECK(umb_curve_init(&c, t, v, 6, UMB_CURVE_SMOOTH) == 0);
    int outside = 0;
    for (int i = 0; i + 1 < 6; i++) {
        const double lo = fmin(v[i], v[i + 1]), hi = fmax(v[i], v[i + 1]);
        for (int k = 0; k <= 1000; k++) {
            const double x = umb_curve_eval(&c, t[i] + (t[i + 1] - t[i]) * k / 1000.0);
            outside += x < lo || x > hi;
        }
    }
    CHECK(outside == 0);
    umb_curve_extent e;
    umb_curve_range(&c, &e);
    CHECK(e.lo == 0.0 && e.hi == 180.0);
    umb_curve_free(&c);
}

/* Extrema of a segment with tangents set by hand: keys (0, 0), (1, 0) with m = 4 at both ends
 * make H(s) = 4 s (2s - 1)(s - 1), whose derivative 4 (6 s^2 - 6 s + 1) vanishes at
 * s = 1/2 -+ sqrt(3)/6, where H = +-2 sqrt(3)/9. */
static void test_analytic_extrema(void)
{
    const double t[] = {0, 1}, v[] = {0, 0};
    umb_curve c;
    CHECK(umb_curve_init(&c, t, v, 2, UMB_CURVE_SMOOTH) == 0);
    c.m[0] = c.m[1] = 4.0;
    umb_curve_extent e;
    umb_curve_range(&c, &e);
    CHECK_NEAR(e.hi, 2.0 * sqrt(3.0) / 9.0, 1e-15);
    CHECK_NEAR(e.t_hi, 0.5 - sqrt(3.0) / 6.0, 1e-15);
    CHECK_NEAR(e.lo, -2.0 * sqrt(3.0) / 9.0, 1e-15);
    CHECK_NEAR(e.t_lo, 0.5 + sqrt(3.0) / 6.0, 1e-15);
    CHECK(e.k_hi == 0 && e.k_lo == 0);
    /* linear in the cubic's place (A = 0): m0 = m1 = dv gives a straight line, no interior */
    c.m[0] = c.m[1] = 0.0;
    c.v[1] = 0.0;
    umb_curve_range(&c, &e);
    CHECK(e.lo == 0.0 && e.hi == 0.0);
    umb_curve_free(&c);
}

static void test_refused(void)
{
    umb_curve c;
    const double t[] = {0, 1, 1}, v[] = {1, 2, 3};
    CHECK(umb_curve_init(&c, t, v, 3, UMB_CURVE_LINEAR) != 0);   /* equal times */
    const double t2[] = {2, 1}, v2[] = {1, 2};
    CHECK(umb_curve_init(&c, t2, v2, 2, UMB_CURVE_SMOOTH) != 0); /* decreasing */
    CHECK(umb_curve_init(&c, t2, v2, 0, UMB_CURVE_SMOOTH) != 0); /* no keys */
    const double t3[] = {0, NAN}, v3[] = {1, 2};
    CHECK(umb_curve_init(&c, t3, v3, 2, UMB_CURVE_SMOOTH) != 0);
}

int main(void)
{
    test_linear();
    test_smooth_values();
    test_no_overshoot();
    test_analytic_extrema();
    test_refused();
    CHECK_DONE();
}
