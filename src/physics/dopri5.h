/*
 * dopri5.h - the Dormand-Prince 5(4) step and its step-size controller, for every tracer.
 *
 * Dormand and Prince 1980; tableau as in Hairer, Norsett and Wanner, Solving ODEs I, table 5.2.
 * The step is first-same-as-last: k1 = f(y) is given and k7 = f(y5) comes back, which is the
 * next step's k1 and, with y and y5, the cubic Hermite dense output of hermite.h.
 * Header-only and generic over the state dimension n and a derivative callback: inlined with
 * a constant n and a known callback, the loops unroll and the callback inlines, so the
 * two-component Binet driver pays nothing for the generality.
 */
#ifndef UMBRA_DOPRI5_H
#define UMBRA_DOPRI5_H

#include <math.h>

#define UMB_DOPRI5_MAX_DIM 16

/* The step and the callbacks handed to it are inlined outright: the callback only becomes a
 * direct call once the step is inlined, too late for the compiler's own choice (Kerr: 6% more
 * instructions with an outlined derivative). */
#if defined(__GNUC__)
#define UMB_DOPRI5_INLINE static inline __attribute__((always_inline))
#else
#define UMB_DOPRI5_INLINE static inline
#endif

/* dy/dx of the first n components of y, into d. */
typedef void (*umb_ode_rhs)(const void *ctx, const double *y, double *d, int n);

/*
 * One step of length h from y (k1 = f(y)) on the first n components (n <= UMB_DOPRI5_MAX_DIM, a
 * constant at each call site: then the loops unroll, and the compiler sees every stage written);
 * the fifth-order solution into y5 and f(y5) into k7. Returns the scaled error norm over the
 * first nerr components, sqrt(mean((e_i / (atol + rtol max(|y_i|, |y5_i|)))^2)) (Hairer eq.
 * 4.11; e = the difference of the fifth- and embedded fourth-order solutions), INFINITY if it
 * is not finite.
 */
UMB_DOPRI5_INLINE double umb_dopri5_step(umb_ode_rhs f, const void *ctx, const int n,
                                        const int nerr,
                                        const double *y, const double *k1, double h,
                                        double rtol, double atol, double *y5, double *k7)
{
    double k2[UMB_DOPRI5_MAX_DIM], k3[UMB_DOPRI5_MAX_DIM], k4[UMB_DOPRI5_MAX_DIM],
        k5[UMB_DOPRI5_MAX_DIM], k6[UMB_DOPRI5_MAX_DIM], t[UMB_DOPRI5_MAX_DIM];
    for (int i = 0; i < n; i++)
        t[i] = y[i] + h * (1.0 / 5.0) * k1[i];
    f(ctx, t, k2, n);
    for (int i = 0; i < n; i++)
        t[i] = y[i] + h * (3.0 / 40.0 * k1[i] + 9.0 / 40.0 * k2[i]);
    f(ctx, t, k3, n);
    for (int i = 0; i < n; i++)
        t[i] = y[i] + h * (44.0 / 45.0 * k1[i] - 56.0 / 15.0 * k2[i] + 32.0 / 9.0 * k3[i]);
    f(ctx, t, k4, n);
    for (int i = 0; i < n; i++)
        t[i] = y[i] + h * (19372.0 / 6561.0 * k1[i] - 25360.0 / 2187.0 * k2[i] +
                           64448.0 / 6561.0 * k3[i] - 212.0 / 729.0 * k4[i]);
    f(ctx, t, k5, n);
    for (int i = 0; i < n; i++)
        t[i] = y[i] + h * (9017.0 / 3168.0 * k1[i] - 355.0 / 33.0 * k2[i] +
                           46732.0 / 5247.0 * k3[i] + 49.0 / 176.0 * k4[i] -
                           5103.0 / 18656.0 * k5[i]);
    f(ctx, t, k6, n);
    for (int i = 0; i < n; i++)
        y5[i] = y[i] + h * (35.0 / 384.0 * k1[i] + 500.0 / 1113.0 * k3[i] + 125.0 / 192.0 * k4[i] -
                            2187.0 / 6784.0 * k5[i] + 11.0 / 84.0 * k6[i]);
    f(ctx, y5, k7, n);
    double sum = 0.0;
    for (int i = 0; i < nerr; i++) {
        const double e = h * (71.0 / 57600.0 * k1[i] - 71.0 / 16695.0 * k3[i] +
                              71.0 / 1920.0 * k4[i] - 17253.0 / 339200.0 * k5[i] +
                              22.0 / 525.0 * k6[i] - 1.0 / 40.0 * k7[i]);
        const double ay = fabs(y[i]), a5 = fabs(y5[i]);
        const double s = atol + rtol * (ay > a5 ? ay : a5); /* not fmax: a libm call here */
        sum += (e / s) * (e / s);
    }
    const double err = sqrt(sum / nerr);
    return isfinite(err) ? err : INFINITY;
}

/* The step is accepted when its error norm is at most 1. */
static inline int umb_dopri5_accepted(double err)
{
    return err <= 1.0;
}

/*
 * The factor on the step just tried for the next try (Hairer, Norsett and Wanner II.4, eq.
 * 4.13 with safety 0.9 and exponent 1/5): a rejected step shrinks by at most 5x (a non-finite
 * error by exactly 5x), an accepted one (err <= 1, so a factor >= 0.9) grows by at most 5x.
 */
static inline double umb_dopri5_factor(double err)
{
    if (!(err <= 1.0))
        return fmax(0.2, 0.9 * pow(err, -0.2));
    return fmin(5.0, 0.9 * pow(fmax(err, 1e-300), -0.2));
}

#endif
