/*
 * test_dopri5.c - the shared integrator pieces against closed forms: the Dormand-Prince step
 * (dopri5.h) converges at order 5 on ODEs with known solutions, its embedded error estimate
 * at order 5 per step, its controller keeps the bounds it promises; the cubic Hermite dense
 * output (hermite.h) is exact on cubics and lands on their known roots; the slab helper finds a
 * disk edge inside a step.
 */
#include <math.h>
#include <stdio.h>

#include "check.h"
#include "physics/binet.h"
#include "physics/dopri5.h"
#include "physics/hermite.h"
#include "physics/slab_layer.h"

/* y' = y, in one component and in two */
static void rhs_exp(const void *ctx, const double *y, double *d, int n)
{
    (void)ctx;
    (void)n;
    d[0] = y[0];
}

static void rhs_exp2(const void *ctx, const double *y, double *d, int n)
{
    (void)ctx;
    (void)n;
    d[0] = y[0];
    d[1] = y[1];
}

/* harmonic oscillator x'' = -x as (x, v) */
static void rhs_osc(const void *ctx, const double *y, double *d, int n)
{
    (void)ctx;
    (void)n;
    d[0] = y[1];
    d[1] = -y[0];
}

/* Fixed steps from 0 to X (n = 1: y' = y, 2: the oscillator): the largest error against the closed form at the end. */
static double fixed_steps(int n, const double *y0, double X, int steps,
                          void (*exact)(double, double *))
{
    double y[4], k1[4], y5[4], k7[4], want[4];
    for (int i = 0; i < n; i++)
        y[i] = y0[i];
    const double h = X / steps;
    (n == 1 ? rhs_exp : rhs_osc)(NULL, y, k1, n);
    for (int s = 0; s < steps; s++) {
        if (n == 1) /* a constant n and callback at each call (dopri5.h) */
            (void)umb_dopri5_step(rhs_exp, NULL, 1, 1, y, k1, h, 1.0, 1.0, y5, k7);
        else
            (void)umb_dopri5_step(rhs_osc, NULL, 2, 2, y, k1, h, 1.0, 1.0, y5, k7);
        for (int i = 0; i < n; i++)
            y[i] = y5[i], k1[i] = k7[i];
    }
    exact(X, want);
    double e = 0.0;
    for (int i = 0; i < n; i++)
        e = fmax(e, fabs(y[i] - want[i]));
    return e;
}

static void exact_exp(double x, double *y)
{
    y[0] = exp(x);
}

static void exact_osc(double x, double *y)
{
    y[0] = cos(x);
    y[1] = -sin(x);
}

/* Global error falls 32x per halving of the step: observed order log2(e(h) / e(h/2)) ~ 5. */
static void test_order_five(void)
{
    const double one[1] = {1.0}, osc[2] = {1.0, 0.0};
    for (int c = 0; c < 2; c++) {
        double prev = 0.0;
        for (int steps = 8; steps <= 64; steps *= 2) {
            const double e = c == 0 ? fixed_steps(1, one, 1.0, steps, exact_exp)
                                    : fixed_steps(2, osc, 2.0, steps, exact_osc);
            CHECK(e > 0.0 && e < 1e-4);
            if (prev > 0.0) {
                const double order = log2(prev / e);
                printf("%s: %2d steps, error %.3e, observed order %.3f\n",
                       c == 0 ? "y' = y" : "oscillator", steps, e, order);
                CHECK(order > 4.75 && order < 5.3);
            }
            prev = e;
        }
    }
}

/* The embedded estimate is the local error of the fourth-order solution: O(h^5) per step. */
static void test_error_estimate_order(void)
{
    const double y[2] = {1.0, 0.0};
    double k1[2], y5[2], k7[2];
    rhs_osc(NULL, y, k1, 2);
    double prev = 0.0;
    for (double h = 0.4; h > 0.02; h *= 0.5) {
        const double err = umb_dopri5_step(rhs_osc, NULL, 2, 2, y, k1, h, 0.0, 1.0, y5, k7);
        if (prev > 0.0)
            CHECK(fabs(log2(prev / err) - 5.0) < 0.3);
        prev = err;
        /* first-same-as-last: k7 is f(y5) exactly */
        double f5[2];
        rhs_osc(NULL, y5, f5, 2);
        CHECK(f5[0] == k7[0] && f5[1] == k7[1]);
    }
}

/* Components past nerr are carried but not error-controlled. */
static void test_error_components(void)
{
    const double y[2] = {1.0, 1.0};
    double k1[2] = {1.0, 1.0}, y5[2], k7[2];
    const double e2 = umb_dopri5_step(rhs_exp2, NULL, 2, 2, y, k1, 0.5, 1e-8, 1e-8, y5, k7);
    const double e1 = umb_dopri5_step(rhs_exp2, NULL, 2, 1, y, k1, 0.5, 1e-8, 1e-8, y5, k7);
    CHECK(e1 == e2); /* the two components are equal: the mean over one or two is the same */
    CHECK_NEAR(y5[1], exp(0.5), 1e-5);
    /* a non-finite derivative gives an infinite error, never NaN */
    const double bad[1] = {NAN};
    CHECK(umb_dopri5_step(rhs_exp, NULL, 1, 1, bad, bad, 0.1, 1e-8, 1e-8, y5, k7) == INFINITY);
}

static void test_controller(void)
{
    CHECK(umb_dopri5_accepted(1.0) && !umb_dopri5_accepted(1.0000001));
    CHECK(!umb_dopri5_accepted(NAN) && !umb_dopri5_accepted(INFINITY));
    CHECK(umb_dopri5_factor(0.0) == 5.0);        /* growth at most 5x */
    CHECK(umb_dopri5_factor(1e-30) == 5.0);
    CHECK(umb_dopri5_factor(INFINITY) == 0.2);   /* shrink at most 5x */
    CHECK(umb_dopri5_factor(NAN) == 0.2);
    CHECK(umb_dopri5_factor(1e30) == 0.2);
    CHECK(umb_dopri5_factor(1.0) == 0.9);        /* the safety factor */
    CHECK_NEAR(umb_dopri5_factor(32.0), 0.45, 1e-15); /* 0.9 / 32^(1/5) */
    CHECK(umb_dopri5_factor(1.5) < 0.9);

    /* Adaptive y' = y on [0, 2] at tolerance 1e-10: the global error stays near it. */
    for (int t = 0; t < 3; t++) {
        const double tol = t == 0 ? 1e-6 : t == 1 ? 1e-8 : 1e-10;
        double x = 0.0, y[1] = {1.0}, k1[1] = {1.0}, y5[1], k7[1], h = 0.01;
        int steps = 0;
        while (x < 2.0 && steps < 10000) {
            const double ht = fmin(h, 2.0 - x);
            const double err = umb_dopri5_step(rhs_exp, NULL, 1, 1, y, k1, ht, tol, tol, y5, k7);
            steps++;
            h = ht * umb_dopri5_factor(err);
            if (!umb_dopri5_accepted(err))
                continue;
            x += ht;
            y[0] = y5[0], k1[0] = k7[0];
        }
        printf("adaptive y' = y, tol %.0e: %d steps, relative error %.2e\n", tol, steps,
               fabs(y[0] / exp(2.0) - 1.0));
        CHECK(fabs(y[0] / exp(2.0) - 1.0) < 100.0 * tol);
        CHECK(steps < 200);
    }
}

/* The Binet wrapper is the generic step on umb_binet_deriv, bit for bit. */
static void test_binet_wrapper(void)
{
    const umb_binet_state y = {0.1, 0.07};
    umb_binet_state out;
    const double e = umb_binet_dopri5(y, 0.3, 1e-9, 1e-9, &out);
    const double y0[2] = {y.u, y.w};
    double k1[2], y5[2], k7[2];
    umb_binet_deriv(NULL, y0, k1, 2);
    const double e2 = umb_dopri5_step(umb_binet_deriv, NULL, 2, 2, y0, k1, 0.3, 1e-9, 1e-9, y5,
                                      k7);
    CHECK(e == e2 && out.u == y5[0] && out.w == y5[1]);
}

/* g(x) = (x - x1)(x - x2)(x - x3) and g'. */
static double cubic(double x, double *d, const double r[3])
{
    *d = (x - r[1]) * (x - r[2]) + (x - r[0]) * (x - r[2]) + (x - r[0]) * (x - r[1]);
    return (x - r[0]) * (x - r[1]) * (x - r[2]);
}

static void test_hermite(void)
{
    /* The interpolant of a cubic is the cubic: one root 0.6 in a step of length 2. */
    const double roots[3] = {0.6, -1.0, 3.4}, h = 2.0;
    double f0, f1;
    const double g0 = cubic(0.0, &f0, roots), g1 = cubic(h, &f1, roots);
    for (int i = 0; i <= 8; i++) {
        const double t = i / 8.0;
        double d;
        CHECK_NEAR(umb_hermite_eval(t, g0, h * f0, g1, h * f1), cubic(t * h, &d, roots), 1e-13);
    }
    double dm;
    CHECK_NEAR(umb_hermite_mid(h, g0, f0, g1, f1), cubic(0.5 * h, &dm, roots), 1e-14);
    for (int bits = 40; bits <= 50; bits += 10) {
        const double t = umb_hermite_root(g0 > 0.0 ? 1.0 : -1.0, h, g0, f0, g1, f1, bits);
        /* the upper end of the last bracket: at or past the root, within 2^-bits */
        CHECK(t >= 0.3 - 1e-16 && t - 0.3 <= ldexp(1.0, -bits) + 1e-16);
    }
    /* the sign argument alone says which side is "before": g0 = 0 at the start */
    const double r2[3] = {0.0, 1.0, -2.0}; /* roots 0 and 1 over [0, 1]: g < 0 between */
    double e0, e1;
    const double a0 = cubic(0.0, &e0, r2), a1 = cubic(1.0, &e1, r2);
    CHECK(umb_hermite_root(-1.0, 1.0, a0, e0, a1, e1, 40) == 1.0); /* the root at the end */
    /* a root exactly at a bisection point: the upper end lands on it exactly */
    const double r3[3] = {0.25, 5.0, -5.0};
    const double b0 = cubic(0.0, &e0, r3), b1 = cubic(1.0, &e1, r3);
    CHECK(umb_hermite_root(b0 > 0.0 ? 1.0 : -1.0, 1.0, b0, e0, b1, e1, 40) == 0.25);
}

/* A step that crosses r_in inside the slab is cut at the crossing. */
static void test_slab_edge(void)
{
    umb_trace_opts opts = {0};
    opts.disk = 1;
    opts.r_in = 6.0;
    opts.r_out = 20.0;
    umb_layer layer = {0};
    layer.thickness = 0.3;
    /* u linear in the parameter: from r = 8 to r = 5 over h = 1, u' constant */
    const double u0 = 1.0 / 8.0, u1 = 1.0 / 5.0, du = u1 - u0;
    const double f = umb_slab_edge_fraction(&layer, &opts, 1.0, u0, du, 0.0, u1, du, 0.0, 50);
    CHECK_NEAR(f, (1.0 / 6.0 - u0) / du, 1e-14);
    /* far above the slab (|z| >= X H at both ends): not cut */
    CHECK(umb_slab_edge_fraction(&layer, &opts, 1.0, u0, du, 0.5, u1, du, 0.5, 50) == 1.0);
    /* no edge inside: not cut */
    CHECK(umb_slab_edge_fraction(&layer, &opts, 1.0, 1.0 / 8.0, 0.01, 0.0, 1.0 / 7.0, 0.01, 0.0,
                                 50) == 1.0);
    CHECK(umb_layer_extent(&layer) == 6.0);
    CHECK_NEAR(umb_slab_simpson(2.0, 1.0, 4.0, 9.0), 2.0 / 6.0 * 26.0, 1e-15);
}

int main(void)
{
    test_order_five();
    test_error_estimate_order();
    test_error_components();
    test_controller();
    test_binet_wrapper();
    test_hermite();
    test_slab_edge();
    CHECK_DONE();
}
