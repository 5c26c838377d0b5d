/* screen_ray.h - test helper: the Schwarzschild ray of a distant observer's screen point.
 *
 * Written out here, not taken from camera.c, so the tests compare the tracers with rays built
 * independently of the renderer: the observer at polar angle th, azimuth 0, looks along -e_r;
 * the screen point (alpha, beta) on (e_phi, -e_theta) is the ray's offset, b = |(alpha, beta)|,
 * and the orbit plane holds e_r and the offset (Bardeen 1973's screen at a = 0). */
#ifndef UMBRA_TEST_SCREEN_RAY_H
#define UMBRA_TEST_SCREEN_RAY_H

#include <math.h>

#include "physics/geodesic.h"

static inline void schw_from_screen(double th, double alpha, double beta, umb_ray *sr)
{
    const double er[3] = {sin(th), 0.0, cos(th)}, eth[3] = {cos(th), 0.0, -sin(th)};
    const double eph[3] = {0.0, 1.0, 0.0};
    const double b = sqrt(alpha * alpha + beta * beta);
    for (int i = 0; i < 3; i++) {
        sr->ex[i] = er[i];
        sr->ey[i] = (alpha * eph[i] - beta * eth[i]) / b;
    }
    sr->u0 = 0.0;
    sr->w0 = 1.0 / b;
    sr->b = b;
    sr->radial = 0;
}

#endif
