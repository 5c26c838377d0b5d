/*
 * binet.h - the Schwarzschild photon orbit as a first-order system, and its one-step methods
 * (rk4 here, Dormand-Prince through dopri5.h).
 *
 * y = (u, w) with u = 1/r, w = du/dphi:   u' = w,   w' = 3u^2 - u   (Binet form of the null
 * geodesic; Chandrasekhar 1983, eq. 20.8). Header-only so the steppers inline into the driver.
 */
#ifndef UMBRA_BINET_H
#define UMBRA_BINET_H

#include <math.h>
#include <stddef.h>

#include "physics/dopri5.h"

typedef struct {
    double u, w;
} umb_binet_state;

static inline umb_binet_state umb_binet_rhs(umb_binet_state y)
{
    umb_binet_state d = {y.w, y.u * (3.0 * y.u - 1.0)};
    return d;
}

static inline umb_binet_state umb_binet_axpy(umb_binet_state y, double h, umb_binet_state k)
{
    umb_binet_state r = {y.u + h * k.u, y.w + h * k.w};
    return r;
}

/* Classical fourth-order Runge-Kutta step (Kutta 1901). */
static inline umb_binet_state umb_rk4_step(umb_binet_state y, double h)
{
    const umb_binet_state k1 = umb_binet_rhs(y);
    const umb_binet_state k2 = umb_binet_rhs(umb_binet_axpy(y, 0.5 * h, k1));
    const umb_binet_state k3 = umb_binet_rhs(umb_binet_axpy(y, 0.5 * h, k2));
    const umb_binet_state k4 = umb_binet_rhs(umb_binet_axpy(y, h, k3));
    umb_binet_state r = {y.u + h / 6.0 * (k1.u + 2.0 * k2.u + 2.0 * k3.u + k4.u),
                         y.w + h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w)};
    return r;
}

/* The same system as a dopri5.h derivative, y = (u, w). */
UMB_DOPRI5_INLINE void umb_binet_deriv(const void *ctx, const double *y, double *d, int n)
{
    (void)ctx;
    (void)n;
    const umb_binet_state s = umb_binet_rhs((umb_binet_state){y[0], y[1]});
    d[0] = s.u;
    d[1] = s.w;
}

/* Dormand-Prince 5(4) step (dopri5.h) on the Binet system: the fifth-order solution in *out,
 * the scaled error norm over both components returned. */
UMB_DOPRI5_INLINE double umb_binet_dopri5(umb_binet_state y, double h, double rtol, double atol,
                                      umb_binet_state *out)
{
    const double y0[2] = {y.u, y.w};
    double k1[2], y5[2], k7[2];
    umb_binet_deriv(NULL, y0, k1, 2);
    const double err = umb_dopri5_step(umb_binet_deriv, NULL, 2, 2, y0, k1, h, rtol, atol, y5, k7);
    out->u = y5[0];
    out->w = y5[1];
    return err;
}

#endif
