/*
 * test_kerr_lensing.c - the closed-form Kerr orbit (kerr_exact.h) against published lensing:
 * the weak-deflection series of equatorial rays.
 *
 * A ray in the equatorial plane with impact parameter b (Bardeen's |alpha| for a distant
 * observer at theta_o = 90 deg, beta = 0) is bent by
 *     alpha_hat = 4/b + (15 pi / 4)/b^2 + (128/3)/b^3 + (3465 pi / 64)/b^4
 *                 - s (4 a / b^2 + 10 pi a / b^3) + 4 a^2 / b^3 + O(a b^-4, b^-5),
 * s = sign(lambda): a photon with lambda a > 0 is prograde and bent less (Sereno and De Luca 2006,
 * PRD 74 123009, the equatorial series; Iyer and Petters 2007, GRG 39 1563, the bending angle
 * of Kerr; the a = 0 terms are Keeton and Petters 2005, PRD 72 104006). The backward
 * ray from the camera at phi = 0 leaves with |phi_inf| = pi + alpha_hat.
 *
 * Tolerance: the dropped terms, (300 |a| + 20) / b^4 (the spin's fourth-order terms come out as
 * about -196 s a + 57 a^2, at most 254 at a = 0.998; the fifth-order Schwarzschild term
 * (3584/5)/b^5 is below 1 / b^4 here), plus 1e-13 for the rounding of phi_inf ~ pi: 3e-10 at
 * b = 1000, far below the spin's first term 4 a / b^2 (4e-6 at a = 1) and its second, 10 pi a / b^3
 * (3e-8), so the test pins the frame dragging's first two orders and the a^2 term's sign.
 */
#include <math.h>

#include "check.h"
#include "physics/constants.h"
#include "physics/kerr.h"
#include "physics/kerr_exact.h"

static double series(double a, double b, int s)
{
    const double b2 = b * b, b3 = b2 * b;
    return 4.0 / b + 15.0 * UMB_PI / 4.0 / b2 + 128.0 / 3.0 / b3 + 3465.0 * UMB_PI / 64.0 / (b2 * b2) -
           s * (4.0 * a / b2 + 10.0 * UMB_PI * a / b3) + 4.0 * a * a / b3;
}

static void test_weak_deflection(void)
{
    static const double spins[] = {0.0, 0.5, 0.9, 0.998, -0.9};
    static const double bs[] = {1000.0, 2000.0, 4000.0, 8000.0};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof spins / sizeof spins[0]; i++)
        for (int sgn = -1; sgn <= 1; sgn += 2)
            for (size_t j = 0; j < sizeof bs / sizeof bs[0]; j++) {
                const double a = spins[i], b = bs[j];
                umb_kerr_ray ray;
                CHECK(umb_kerr_ray_distant(a, 0.5 * UMB_PI, sgn * b, 0.0, &ray) == 0);
                umb_kx_orbit o;
                CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI) == 0);
                double th, ph;
                CHECK(umb_kx_escape_direction(&o, &th, &ph) == 0);
                CHECK_NEAR(th, 0.5 * UMB_PI, 1e-12); /* it stays in the plane */
                const double lambda = ray.lz / ray.e;
                const int s = lambda > 0.0 ? 1 : -1;
                const double got = fabs(ph) - UMB_PI, want = series(a, b, s);
                const double tol = (300.0 * fabs(a) + 20.0) / pow(b, 4.0) + 1e-13;
                const double resid = fabs(got - want) * pow(b, 4.0);
                if (resid > worst)
                    worst = resid;
                CHECK_NEAR(got, want, tol);
                /* the spin's share alone, measured against the a = 0 ray: the first order of
                 * the frame dragging, -s 4 a / b^2, to the next order's size */
                if (a != 0.0) {
                    umb_kerr_ray r0;
                    umb_kx_orbit o0;
                    double th0, ph0;
                    CHECK(umb_kerr_ray_distant(0.0, 0.5 * UMB_PI, sgn * b, 0.0, &r0) == 0);
                    CHECK(umb_kx_orbit_init(&o0, &r0, UMB_KX_PHI) == 0);
                    CHECK(umb_kx_escape_direction(&o0, &th0, &ph0) == 0);
                    const double drag = (fabs(ph) - fabs(ph0)) * b * b;
                    CHECK_NEAR(drag, -s * 4.0 * a, 40.0 * fabs(a) / b);
                }
            }
    printf("weak deflection: worst |closed form - series| b^4 = %.1f\n", worst);
}

int main(void)
{
    test_weak_deflection();
    CHECK_DONE();
}
