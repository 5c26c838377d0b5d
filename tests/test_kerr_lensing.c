/*
 * test_kerr_lensing.c - the closed-form Kerr orbit (kerr_exact.h) against published lensing:
 * the weak-deflection series of equatorial rays, and the photon ring's demagnification.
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
#include <stdio.h>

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

/* K(m) by the arithmetic-geometric mean (m < 1, negative too): independent of elliptic.c */
static double ellk(double m)
{
    double x = 1.0, y = sqrt(1.0 - m);
    for (int i = 0; i < 40; i++) {
        const double t = 0.5 * (x + y);
        y = sqrt(x * y);
        x = t;
    }
    return UMB_PI / (2.0 * x);
}

/* Equatorial crossings of the escaping ray at the critical point (al, be) pushed out by a
 * factor 1 + d on the screen; -1 if it is not an escaping closed-form orbit. */
static int crossings(double a, double th, double al, double be, double d)
{
    umb_kerr_ray ray;
    umb_kx_orbit o;
    if (umb_kerr_ray_distant(a, th, al * (1.0 + d), be * (1.0 + d), &ray) != 0 ||
        umb_kx_orbit_init(&o, &ray, 0) != 0 || !o.escapes)
        return -1;
    return umb_kx_crossing_count(&o);
}

/*
 * Each equatorial crossing more is a ray e^-gamma closer to the critical curve: gamma is the
 * Lyapunov exponent of the photon shell's orbit r~ per half libration (Gralla and Lupsasca 2020,
 * PRD 101 044031; Johnson et al. 2020, Sci. Adv. 6 eaaz1310):
 *     gamma = 4 r~ sqrt(chi) / sqrt(-u- a^2) K(u+/u-),  chi = 1 - Delta(r~) / (r~ (r~ - 1)^2),
 *     u+- = D +- sqrt(D^2 + eta/a^2),  D = (1 - (eta + lambda^2)/a^2) / 2,
 * pi for Schwarzschild (a subring e^-pi = 1/23 the width of the one before). Measured here: the
 * screen offsets d_n at which the crossing count steps from n to n + 1 (bisection in ln d) for
 * the next four steps from d = 0.1, and ln(d_n / d_n+1) / gamma, which tends to 1 with an error
 * shrinking by about e^-gamma a step (the ray's approach is exponential only asymptotically).
 */
static void test_ring_demagnification(void)
{
    static const double spins[] = {0.001, 0.5, 0.9, 0.998, -0.7};
    static const double incl[] = {17.0, 60.0, 90.0};
    for (size_t i = 0; i < sizeof spins / sizeof spins[0]; i++)
        for (size_t j = 0; j < sizeof incl / sizeof incl[0]; j++) {
            const double a = spins[i], th = incl[j] * UMB_PI / 180.0;
            double r_lo = -1.0, r_hi = -1.0, al, be;
            for (double r = 1.0; r <= 4.5; r += 1e-3) /* the orbits seen from th */
                if (umb_kerr_critical_screen(a, th, r, &al, &be) == 0 && be > 0.0) {
                    if (r_lo < 0.0)
                        r_lo = r;
                    r_hi = r;
                }
            CHECK(r_lo > 0.0);
            const double r = 0.5 * (r_lo + r_hi);
            CHECK(umb_kerr_critical_screen(a, th, r, &al, &be) == 0);
            double lam, eta;
            umb_kerr_critical(a, r, &lam, &eta);
            const double delta = r * r - 2.0 * r + a * a;
            const double chi = 1.0 - delta / (r * (r - 1.0) * (r - 1.0));
            const double dd = 0.5 * (1.0 - (eta + lam * lam) / (a * a));
            const double root = sqrt(dd * dd + eta / (a * a));
            const double up = dd + root, um = dd - root;
            const double gamma = 4.0 * r * sqrt(chi) / sqrt(-um * a * a) * ellk(up / um);
            double prev = 0.0, lo = log(0.1), dev[4];
            const int n0 = crossings(a, th, al, be, 0.1);
            CHECK(n0 >= 0);
            int steps = 0;
            for (int n = n0; n < n0 + 5; n++) {
                double L = lo, H = log(1e-15);
                CHECK(crossings(a, th, al, be, exp(H)) > n);
                for (int it = 0; it < 100; it++) {
                    const double M = 0.5 * (L + H);
                    if (crossings(a, th, al, be, exp(M)) <= n)
                        L = M;
                    else
                        H = M;
                }
                if (n > n0)
                    dev[steps++] = (prev - L) / gamma - 1.0;
                prev = L;
                lo = L;
            }
            printf("a = %6.3f, inclination %2.0f: r~ %.4f gamma %.6f, ln(d_n/d_n+1)/gamma - 1 ="
                   " %.1e %.1e %.1e %.1e\n", a, incl[j], r, gamma, dev[0], dev[1], dev[2],
                   dev[3]);
            if (a == 0.001)
                CHECK_NEAR(gamma, UMB_PI, 1e-5);
            CHECK(fabs(dev[2]) < 2e-3 && fabs(dev[3]) < 2e-4);
            /* converging like e^-gamma a step (0.08-0.1 here; 0.3 allows for the bisection's
             * 1e-30 relative in d and the step's own irregularity); 1e-6 floors the test where
             * the deviation is already at the level of the fourth step's */
            for (int k = 1; k < 4; k++)
                CHECK(fabs(dev[k]) < 0.3 * fabs(dev[k - 1]) + 1e-6);
        }
}

int main(void)
{
    test_weak_deflection();
    test_ring_demagnification();
    CHECK_DONE();
}
