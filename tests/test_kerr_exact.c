/*
 * test_kerr_exact.c - the closed-form Kerr orbit (kerr_exact.h) against the roots' defining
 * equations, the numerical Mino-time tracer (kerr.h, dopri5 at tolerance 1e-13) and the
 * Schwarzschild closed form (analytic.h).
 *
 * Tolerances. The tracer at 1e-13 is itself good to ~1e-11 relative in r, phi and t over the
 * first four crossings (the worst are crossings near the photon shell, where errors grow with
 * each winding), so the closed form must agree to 1e-9 relative, the target this layer is built
 * for; the printed worst values show the real agreement. Mino times of captured rays are
 * compared at the tracer's stopping radius r+ (1 + 1e-9), not at r+.
 */
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <time.h>

#include "check.h"
#include "physics/analytic.h"
#include "physics/constants.h"
#include "physics/kerr.h"
#include "physics/kerr_exact.h"

#define DEG (UMB_PI / 180.0)

/* splitmix64 (Steele, Lea and Flood 2014) -> uniform [0, 1) */
static uint64_t rng_state = 0x4B58ull;
static double urand(void)
{
    uint64_t x = (rng_state += 0x9E3779B97F4A7C15ull);
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    x ^= x >> 31;
    return (double)(x >> 11) * (1.0 / 9007199254740992.0);
}

static const double SPINS[5] = {0.001, 0.5, 0.9, 0.998, -0.7};

/* |R(r)| over the sum of the magnitudes of its terms: the relative residual of a root */
static double root_residual(double a, double lam, double eta, double r)
{
    /* the depressed form r^4 + A r^2 + B r + C (GL eq. 93), not (r^2 + a^2 - a lambda)^2 - ...,
     * whose terms cancel by far more than R near a small root */
    const double A = a * a - eta - lam * lam, B = 2.0 * (eta + (lam - a) * (lam - a)),
                 C = -a * a * eta;
    const double scale = r * r * r * r + fabs(A) * r * r + fabs(B * r) + fabs(C);
    return fabs(((r * r + A) * r + B) * r + C) / scale;
}

static void test_roots(void)
{
    double worst = 0.0;
    int n_turn = 0, n_complex = 0;
    for (int i = 0; i < 2000; i++) {
        const double a = i < 1000 ? SPINS[i % 5] : 2.0 * urand() - 1.0;
        const double lam = 20.0 * urand() - 10.0, eta = 30.0 * urand() * urand();
        umb_kx_roots q;
        CHECK(umb_kx_radial_roots(a, lam, eta, &q) == 0);
        if (q.cls == UMB_KX_COMPLEX2) {
            n_complex++;
            CHECK(q.r1 < q.r2 && q.r2 < umb_kerr_horizon(a) && q.r4 > 0.0);
            /* Vieta: the roots sum to zero, so 2 re = -(r1 + r2) */
            CHECK_NEAR(2.0 * q.r3, -(q.r1 + q.r2), 1e-12 * (fabs(q.r1) + fabs(q.r2)));
            worst = fmax(worst,
                         fmax(root_residual(a, lam, eta, q.r1), root_residual(a, lam, eta, q.r2)));
        } else {
            CHECK(q.cls == UMB_KX_TURN || q.cls == UMB_KX_FALL);
            n_turn += q.cls == UMB_KX_TURN;
            CHECK(q.r1 <= q.r2 && q.r2 <= q.r3 && q.r3 <= q.r4);
            CHECK((q.cls == UMB_KX_TURN) == (q.r4 >= umb_kerr_horizon(a)));
            const double rr[4] = {q.r1, q.r2, q.r3, q.r4};
            for (int k = 0; k < 4; k++)
                worst = fmax(worst, root_residual(a, lam, eta, rr[k]));
        }
    }
    CHECK(worst < 1e-14);
    CHECK(n_turn > 300 && n_complex > 300);
    /* the spherical photon orbits: a double root r3 = r4 = r_c (Bardeen 1973), whose split is
     * sqrt of the rounding of the coefficients, so 1e-6 relative; just outside the shadow
     * (larger eta at the same lambda) it splits into a turning point, just inside it turns
     * into a complex pair */
    for (int s = 0; s < 5; s++) {
        const double a = SPINS[s];
        double rlo, rhi;
        umb_kerr_photon_orbits(a, &rlo, &rhi);
        for (int j = 1; j < 8; j++) {
            const double rc = rlo + (rhi - rlo) * j / 8.0;
            double lam, eta;
            umb_kerr_critical(a, rc, &lam, &eta);
            umb_kx_roots q;
            CHECK(umb_kx_radial_roots(a, lam, eta, &q) == 0);
            if (q.cls != UMB_KX_COMPLEX2) {
                CHECK_NEAR(q.r4, rc, 1e-6 * rc);
                CHECK_NEAR(q.r3, rc, 1e-6 * rc);
            } else {
                CHECK_NEAR(q.r3, rc, 1e-6 * rc);
                CHECK(q.r4 < 1e-6 * rc);
            }
            /* classification holds to 1e-12 of the critical curve (the rounding of R's
             * coefficients is ~1e-16 of them); at a = 0.001 only to 1e-9, because the
             * reference eta itself, r^3 (4 a^2 - r (r - 3)^2) / (a^2 (r - 1)^2), loses ~1e-10
             * to the cancellation of two terms of size a^2 */
            for (double d = 1e-6; d >= (fabs(a) < 0.01 ? 1e-9 : 1e-12); d *= 1e-3) {
                umb_kx_roots qo, qi;
                umb_kx_radial_roots(a, lam, eta * (1.0 + d), &qo);
                umb_kx_radial_roots(a, lam, eta * (1.0 - d), &qi);
                CHECK(qo.cls == UMB_KX_TURN);
                CHECK(qi.cls == UMB_KX_COMPLEX2);
            }
        }
    }
    /* the nearly double pair near the critical curve, eta = eta_c (1 +- delta): each root's
     * forward error |R(r)| / (|R'(r)| |r|), with R evaluated in long double (64-bit mantissa,
     * an independent evaluation whose own noise, ~1e-17 absolute over |R'| ~ 1e-5 at
     * delta = 1e-12, is ~1e-13), must stay below 1e-12 down to delta = 1e-12 (the Ferrari
     * split alone is off there by up to 7e-10 of r, 1e-4 of r4 - r3) */
    double worst_pair = 0.0;
    for (int s = 1; s < 5; s++) {
        const double a = SPINS[s];
        double rlo, rhi;
        umb_kerr_photon_orbits(a, &rlo, &rhi);
        for (int j = 1; j < 4; j++) {
            double lam, eta;
            umb_kerr_critical(a, rlo + (rhi - rlo) * j / 4.0, &lam, &eta);
            for (double d = 1e-8; d >= 1e-12; d *= 1e-2) {
                for (int sg = -1; sg <= 1; sg += 2) {
                    const double e = eta * (1.0 + sg * d);
                    umb_kx_roots q;
                    umb_kx_radial_roots(a, lam, e, &q);
                    const long double A = (long double)a * a - e - (long double)lam * lam;
                    const long double B = 2.0L * (e + ((long double)lam - a) * ((long double)lam - a));
                    const long double C = -(long double)a * a * e;
                    long double complex z[2];
                    if (q.cls == UMB_KX_COMPLEX2)
                        z[0] = q.r3 + I * (long double)q.r4, z[1] = q.r3 - I * (long double)q.r4;
                    else
                        z[0] = q.r3, z[1] = q.r4;
                    for (int k = 0; k < 2; k++) {
                        const long double complex r = z[k];
                        const long double complex R = ((r * r + A) * r + B) * r + C;
                        const long double complex D = (4.0L * r * r + 2.0L * A) * r + B;
                        const double fe = (double)(cabsl(R) / (cabsl(D) * cabsl(r)));
                        worst_pair = fmax(worst_pair, fe);
                        CHECK(fe < 1e-12);
                    }
                }
            }
        }
    }
    /* a -> 0: Schwarzschild's r (r^3 - b^2 r + 2 b^2) with b^2 = eta + lambda^2 */
    {
        const double lam = 3.0, eta = 40.0, b2 = eta + lam * lam;
        umb_kx_roots q;
        umb_kx_radial_roots(0.0, lam, eta, &q);
        CHECK(q.r2 == 0.0);
        const double rr[3] = {q.r1, q.r3, q.r4};
        for (int k = 0; k < 3; k++)
            CHECK(fabs(rr[k] * rr[k] * rr[k] - b2 * rr[k] + 2.0 * b2) < 1e-12 * b2 * fabs(rr[k]));
    }
    /* eta < 0 near the axis (|lambda| < a): mostly two complex pairs r1 +- i r2, r3 +- i r4 */
    int n_four = 0;
    for (int i = 0; i < 500; i++) {
        const double a = (i % 2 ? 1.0 : -1.0) * (0.2 + 0.8 * urand());
        const double lam = (2.0 * urand() - 1.0) * fabs(a), eta = -urand() * (a * a - lam * lam);
        umb_kx_roots q;
        CHECK(umb_kx_radial_roots(a, lam, eta, &q) == 0);
        if (q.cls != UMB_KX_COMPLEX4)
            continue;
        n_four++;
        CHECK_NEAR(q.r1, -q.r3, 1e-15 * fabs(q.r3)); /* the roots sum to zero */
        const double A = a * a - eta - lam * lam, B = 2.0 * (eta + (lam - a) * (lam - a)),
                     C = -a * a * eta;
        const double complex z[2] = {q.r1 + I * q.r2, q.r3 + I * q.r4};
        for (int k = 0; k < 2; k++) {
            const double complex r = z[k];
            const double m = cabs(r);
            const double scale = m * m * m * m + fabs(A) * m * m + fabs(B) * m + fabs(C);
            worst = fmax(worst, cabs(((r * r + A) * r + B) * r + C) / scale);
        }
    }
    CHECK(n_four > 200);
    CHECK(worst < 1e-14);
    printf("roots: worst relative residual %.2g (%d turning, %d complex pairs, %d all complex); "
           "nearly double pairs: worst forward error %.2g\n",
           worst, n_turn, n_complex, n_four, worst_pair);
}

static void test_angular_roots(void)
{
    double worst = 0.0;
    for (int i = 0; i < 1000; i++) {
        const double a = 2.0 * urand() - 1.0, lam = 20.0 * urand() - 10.0;
        const double eta = i % 10 == 0 ? 1e-12 * urand() : 30.0 * urand();
        double up, A, B;
        umb_kx_angular_roots(a, lam, eta, &up, &A, &B);
        CHECK(up > 0.0 && up <= 1.0 && A >= 0.0 && B > 0.0);
        /* Theta(theta+) = eta + a^2 u+ - lambda^2 u+/(1 - u+) = 0, and A B = eta a^2 */
        const double one_m = 1.0 - up;
        const double res = fabs(eta * one_m + a * a * up * one_m - lam * lam * up);
        worst = fmax(worst, res / (eta + a * a * up + lam * lam * up));
        CHECK_NEAR(A * B, eta * a * a, 1e-14 * (eta * a * a + 1e-300));
    }
    CHECK(worst < 1e-14);
    /* a -> 0: u+ = eta / (eta + lambda^2), the Schwarzschild orbit plane's inclination */
    double up, A, B;
    umb_kx_angular_roots(1e-12, 2.0, 5.0, &up, &A, &B);
    CHECK_NEAR(up, 5.0 / 9.0, 1e-15);
    printf("angular roots: worst relative residual %.2g\n", worst);
}

/* ---------------------------------------------------------------------------------------- */
/* Against the numerical tracer                                                              */

typedef struct {
    double r, sigma, phi, t; /* worst relative r, sigma (captures: over sigma + 0.01), absolute
                                phi, t relative to 1 + |t| */
    double dir;              /* worst |escape direction - tracer's| */
    int crossings, rays, orders[4];
} worst_t;

static umb_trace_opts tight(int disk, double r_in, double r_out)
{
    umb_trace_opts o = {UMB_INTEGRATOR_DOPRI5, 1e-13, 0.002, 400000, disk, r_in, r_out, 1, 40.0, 1};
    return o;
}

/* One ray: crossings 0-3 (r, Mino time, phi, t), the crossing count, the end and rmin. */
static void compare_ray(const umb_kerr_ray *ray, worst_t *w)
{
    umb_kx_orbit o;
    const int rc = umb_kx_orbit_init(&o, ray, UMB_KX_PHI | UMB_KX_TIME);
    CHECK(rc == 0);
    if (rc != 0) {
        printf("RC a %.17g th %.17g lam %.17g eta %.17g u0 %g du0 %g cls %d\n", ray->a,
               ray->theta_o, ray->lambda, ray->eta, ray->u0, ray->du0, o.roots.cls);
        return;
    }
    umb_trace_opts op = tight(0, 0.0, 0.0);
    umb_trace_result res;
    umb_kerr_detail det;
    umb_kerr_trace(ray, &op, &res, &det);
    CHECK(res.hit == (o.escapes ? UMB_HIT_SKY : UMB_HIT_HORIZON));
    const int nx = umb_kx_crossing_count(&o);
    CHECK(nx == res.order);
    const double sig_num = det.mino * ray->e;
    if (o.escapes) {
        CHECK_NEAR(o.sigma_end, sig_num, 1e-9 * sig_num);
        CHECK_NEAR(o.rmin, res.rmin, 1e-9 * res.rmin);
        w->sigma = fmax(w->sigma, fabs(o.sigma_end / sig_num - 1.0));
        double th_inf, ph_inf;
        CHECK(umb_kx_escape_direction(&o, &th_inf, &ph_inf) == 0);
        /* compared as unit vectors (phi is meaningless on the axis), at 1e-8: for rays 1e-6
         * from the critical curve, winding 5-8 times, the tracer's own direction moves by up
         * to 3e-9 between tolerances 1e-13 and 1e-14 */
        const double d[3] = {sin(th_inf) * cos(ph_inf), sin(th_inf) * sin(ph_inf), cos(th_inf)};
        const double dd = sqrt((d[0] - res.dir[0]) * (d[0] - res.dir[0]) +
                               (d[1] - res.dir[1]) * (d[1] - res.dir[1]) +
                               (d[2] - res.dir[2]) * (d[2] - res.dir[2]));
        CHECK(dd <= 1e-8);
        w->dir = fmax(w->dir, dd);
    } else {
        double th_inf, ph_inf;
        CHECK(umb_kx_escape_direction(&o, &th_inf, &ph_inf) == -1);
        /* the tracer stops at r+ (1 + 1e-9) */
        const double r_cap = umb_kerr_horizon(ray->a) * (1.0 + 1e-9);
        double s_cap = umb_kx_mino_at_radius(&o, r_cap, 0);
        if (s_cap < 0.0) /* an inner orbit turning at r3 first */
            s_cap = umb_kx_mino_at_radius(&o, r_cap, 1);
        CHECK(s_cap >= 0.0 && s_cap <= o.sigma_end);
        /* plus 1e-11 absolute: the tracer lands on that radius to ~1e-12 in Mino time, which
         * for a camera 0.01 M above the horizon (sigma ~ 2e-3) is 1e-9 of it */
        CHECK_NEAR(s_cap, sig_num, 1e-9 * sig_num + 1e-11);
        w->sigma = fmax(w->sigma, fabs(s_cap - sig_num) / (sig_num + 1e-2));
    }
    w->rays++;
    for (int k = 0; k < nx && k < 4 && k < det.n_cross; k++) {
        double s, r, phi, t;
        CHECK(umb_kx_crossing(&o, k, &s, &r, &phi, &t) == 1);
        CHECK_NEAR(r, det.r_cross[k], 1e-9 * det.r_cross[k]);
        /* the general functions of sigma (incomplete angular integrals) agree with the crossing's
         * (complete ones), and I_r inverts r(sigma) on one of the legs */
        if (r < 1e5) {
            CHECK_NEAR(umb_kx_radius(&o, s), r, 1e-12 * r);
            CHECK_NEAR(umb_kx_phi(&o, s), phi, 1e-11 * (1.0 + fabs(phi)));
            CHECK_NEAR(umb_kx_time(&o, s), t, 1e-11 * (1.0 + fabs(t)));
            const double s0 = umb_kx_mino_at_radius(&o, r, 0), s1 = umb_kx_mino_at_radius(&o, r, 1);
            CHECK(fabs(s0 - s) <= 1e-10 * s || fabs(s1 - s) <= 1e-10 * s);
        }
        w->r = fmax(w->r, fabs(r / det.r_cross[k] - 1.0));
        /* the tracer's azimuth, time and Mino time at this crossing: a disk there alone */
        umb_trace_opts od = tight(1, r * (1.0 - 1e-9), r * (1.0 + 1e-9));
        umb_trace_result rd;
        umb_kerr_detail dd;
        umb_kerr_trace(ray, &od, &rd, &dd);
        CHECK(rd.hit == UMB_HIT_DISK && rd.order == k);
        CHECK(umb_kx_outgoing(&o, s) == rd.outgoing_at_hit);
        if (rd.hit != UMB_HIT_DISK || rd.order != k)
            continue;
        const double sn = dd.mino * ray->e;
        CHECK_NEAR(s, sn, 1e-9 * sn);
        w->sigma = fmax(w->sigma, fabs(s / sn - 1.0));
        const double dphi = remainder(phi - rd.hit_azimuth, 2.0 * UMB_PI);
        CHECK(fabs(dphi) <= 1e-9);
        w->phi = fmax(w->phi, fabs(dphi));
        CHECK(rd.time_valid);
        CHECK_NEAR(t, rd.t_emit, 1e-9 * (1.0 + fabs(rd.t_emit)));
        w->t = fmax(w->t, fabs(t - rd.t_emit) / (1.0 + fabs(rd.t_emit)));
        w->crossings++;
        w->orders[k]++;
    }
}

static void test_against_tracer(void)
{
    worst_t w = {0};
    const double incl[6] = {0.0, 17.0 * DEG, 60.0 * DEG, 89.9 * DEG, 90.0 * DEG, UMB_PI};
    for (int s = 0; s < 5; s++) {
        const double a = SPINS[s];
        double rlo, rhi;
        umb_kerr_photon_orbits(a, &rlo, &rhi);
        for (int ti = 0; ti < 6; ti++) {
            const double th = incl[ti];
            /* screen points: a fixed set, random ones, and pairs 1e-6 and 1e-3 either side of
             * the critical curve (rays winding up to four times) */
            double pts[24][2] = {{5, 3},   {-4, 2}, {2, -6},   {0.5, 7},
                                 {-6, -1}, {0, 5},  {3, 0.01}, {0, -8}};
            int np = 8;
            for (int i = 0; i < 6; i++, np++)
                pts[np][0] = 24.0 * urand() - 12.0, pts[np][1] = 24.0 * urand() - 12.0;
            if (th > 0.0 && th < UMB_PI) {
                for (int j = 0; j < 3; j++) {
                    const double rc = rlo + (rhi - rlo) * (0.2 + 0.3 * j);
                    double al, be;
                    if (umb_kerr_critical_screen(a, th, rc, &al, &be) != 0)
                        continue;
                    const double f[4] = {1.0 + 1e-6, 1.0 - 1e-6, 1.0 + 1e-3, 1.0 - 1e-3};
                    for (int e = 0; e < 4 && np < 24; e++, np++)
                        pts[np][0] = al * f[e], pts[np][1] = be * f[e];
                }
            }
            for (int i = 0; i < np; i++) {
                umb_kerr_ray ray;
                CHECK(umb_kerr_ray_distant(a, th, pts[i][0], pts[i][1], &ray) == 0);
                compare_ray(&ray, &w);
            }
        }
        /* ZAMO cameras: far, near (r = 4, inside the ergoregion for a = 0.998 is r < 2), on
         * the axis, looking in and out */
        const double radii[3] = {30.0, 6.0, 1.9};
        for (int i = 0; i < 24; i++) {
            const double r_o = radii[i % 3];
            if (!(r_o > umb_kerr_horizon(a) + 0.05))
                continue;
            const double th = i % 4 == 0 ? 0.0 : UMB_PI * urand();
            double n[3] = {2.0 * urand() - 1.0, 2.0 * urand() - 1.0, 2.0 * urand() - 1.0};
            const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int k = 0; k < 3; k++)
                n[k] /= nn;
            umb_kerr_ray ray;
            CHECK(umb_kerr_ray_zamo(a, r_o, th, n, &ray) == 0);
            umb_kx_orbit o;
            if (umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) != 0)
                continue; /* a camera inside the photon region, or E <= 0: not covered */
            compare_ray(&ray, &w);
        }
    }
    /* ZAMO cameras between the horizon and the photon shell (inside the ergoregion too):
     * TURN orbits seen from their inner region, all captured, some after turning at r3 */
    int inner = 0;
    for (int s = 0; s < 5; s++) {
        const double a = SPINS[s], rp = umb_kerr_horizon(a);
        for (int i = 0; i < 300 && inner < 30 * (s + 1); i++) {
            const double r_o = rp + (3.5 - rp) * urand(), th = UMB_PI * urand();
            double n[3] = {2.0 * urand() - 1.0, 2.0 * urand() - 1.0, 2.0 * urand() - 1.0};
            const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int k = 0; k < 3; k++)
                n[k] /= nn;
            umb_kerr_ray ray;
            umb_kx_orbit o;
            if (umb_kerr_ray_zamo(a, r_o, th, n, &ray) != 0 ||
                umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) != 0 || !o.inner)
                continue;
            inner++;
            compare_ray(&ray, &w);
        }
    }
    CHECK(inner >= 100);
    /* FALL orbits (four real roots, r4 < r+): the prograde side of the shadow of a fast hole;
     * r+ lies above all roots, so the phi and t poles are past the principal-value point */
    int fall = 0;
    for (int i = 0; i < 2000 && fall < 20; i++) {
        const double a = i % 2 ? 0.998 : 0.9999, th = (60.0 + 35.0 * urand()) * DEG;
        umb_kerr_ray ray;
        umb_kx_orbit o;
        umb_kerr_ray_distant(a, th, -1.5 - 0.8 * urand(), 2.0 * urand() - 1.0, &ray);
        if (umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) != 0 ||
            o.roots.cls != UMB_KX_FALL || umb_kx_crossing_count(&o) == 0)
            continue;
        fall++;
        compare_ray(&ray, &w);
    }
    CHECK(fall >= 10);
    CHECK(w.rays > 500);
    CHECK(w.orders[0] > 300 && w.orders[1] > 100 && w.orders[2] > 10 && w.orders[3] > 5);
    printf("against the tracer at 1e-13: %d rays (%d from inside the photon shell, %d FALL), %d "
           "crossings (orders 0-3: %d %d %d %d); worst "
           "relative r %.2g, Mino time %.2g, |dphi| %.2g, |dt|/(1+|t|) %.2g, escape direction "
           "%.2g\n",
           w.rays, inner, fall, w.crossings, w.orders[0], w.orders[1], w.orders[2], w.orders[3],
           w.r, w.sigma, w.phi, w.t, w.dir);
}

/* Where the closed form does not apply it says so (-1) rather than return NaN: |a| = 1, an
 * exact double root, vortical rays (eta < 0), a camera inside the photon region; everything
 * it does return is finite. a = 0.9999 (r+ - r- = 0.028) still agrees with the tracer. */
static void test_coverage(void)
{
    umb_kerr_ray ray;
    umb_kx_orbit o;
    umb_kerr_ray_distant(1.0, 60.0 * DEG, 3.0, 4.0, &ray);
    CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) == -1);
    umb_kerr_ray_distant(-1.0, 60.0 * DEG, 3.0, 4.0, &ray);
    CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) == -1);
    /* eta < 0 (vortical, four complex roots): near the axis with |lambda| < a; from infinity
     * always captured, without crossings: the Mino time to the horizon */
    worst_t wv = {0};
    for (int i = 0; i < 40; i++) {
        const double a = i % 2 ? 0.9 : -0.998, th = i % 4 < 2 ? 0.0 : (1.0 + 2.0 * urand()) * DEG;
        umb_kerr_ray_distant(a, th, 0.6 * urand() - 0.3, 0.6 * urand() - 0.3, &ray);
        CHECK(ray.eta < 0.0);
        CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) == 0);
        CHECK(o.roots.cls == UMB_KX_COMPLEX4 && !o.escapes && umb_kx_crossing_count(&o) == 0);
        compare_ray(&ray, &wv);
    }
    CHECK(wv.rays == 40);
    printf("vortical captures: %d rays, worst relative Mino time %.2g\n", wv.rays, wv.sigma);
    int covered = 0, refused = 0;
    for (int i = 0; i < 3000; i++) {
        const double a = i % 7 == 0 ? (i % 2 ? 1.0 : -1.0) : i % 7 == 1 ? 0.0 : 2.0 * urand() - 1.0;
        const double th = i % 5 == 0   ? 0.0
                          : i % 5 == 1 ? UMB_PI
                          : i % 5 == 2 ? 0.5 * UMB_PI
                                       : UMB_PI * urand();
        const int rc =
            i % 3 == 0
                ? umb_kerr_ray_zamo(a, umb_kerr_horizon(a) + 6.0 * urand() + 1e-3, th,
                                    (double[3]){0.6 * urand() - 0.3, 0.8, 0.6 * urand()}, &ray)
                : umb_kerr_ray_distant(a, th, 20.0 * urand() - 10.0, 20.0 * urand() - 10.0, &ray);
        if (rc != 0)
            continue;
        if (umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) != 0) {
            refused++;
            continue;
        }
        covered++;
        int ok = isfinite(o.sigma_end) && isfinite(o.rmin) && o.sigma_end >= 0.0;
        const int n = umb_kx_crossing_count(&o);
        for (int k = 0; k < n && k < 6; k++) {
            double s, r, phi, t;
            ok = ok && umb_kx_crossing(&o, k, &s, &r, &phi, &t) == 1 && isfinite(r) &&
                 isfinite(phi) && isfinite(t) && r >= o.rp * (1.0 - 1e-12);
        }
        double thi, phi;
        if (umb_kx_escape_direction(&o, &thi, &phi) == 0)
            ok = ok && isfinite(thi) && isfinite(phi);
        CHECK(ok);
    }
    CHECK(covered > 2000);
    /* without UMB_KX_PHI | UMB_KX_TIME: the same r, NaN phi and t */
    umb_kerr_ray_distant(0.9, 60.0 * DEG, 2.0, -6.0, &ray);
    umb_kx_orbit o0;
    CHECK(umb_kx_orbit_init(&o0, &ray, 0) == 0 &&
          umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) == 0);
    {
        double s0, r0, p0, t0, s1, r1, p1, t1;
        CHECK(umb_kx_crossing(&o0, 0, &s0, &r0, &p0, &t0) == 1);
        CHECK(umb_kx_crossing(&o, 0, &s1, &r1, &p1, &t1) == 1);
        CHECK(r0 == r1 && s0 == s1 && isnan(p0) && isnan(t0) && isfinite(p1) && isfinite(t1));
    }
    printf("coverage: %d rays set up, %d refused (|a| = 1, escaping eta < 0, E <= 0, photon "
           "region)\n",
           covered, refused);
    /* a = 0.9999 (r+ - r- = 0.028) and a = 1 - 1e-10 (r+ - r- = 2.8e-5, near the refusal
     * threshold 2e-5, where the partial fractions over r+- cost ~1e-10) */
    const double near1[2] = {0.9999, 1.0 - 1e-10};
    for (int s = 0; s < 2; s++) {
        worst_t w = {0};
        for (int i = 0; i < 40; i++) {
            umb_kerr_ray_distant(near1[s], (10.0 + 4.0 * i) * DEG, 12.0 * urand() - 6.0,
                                 12.0 * urand() - 6.0, &ray);
            compare_ray(&ray, &w);
        }
        CHECK(w.crossings > 30);
        printf("a = 1 - %.0e: %d rays, %d crossings, worst relative r %.2g, |dphi| %.2g, "
               "|dt|/(1+|t|) %.2g\n",
               1.0 - near1[s], w.rays, w.crossings, w.r, w.phi, w.t);
    }
    umb_kerr_ray_distant(1.0 - 1e-11, 60.0 * DEG, 3.0, 4.0, &ray);
    CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) == -1);
}

/* umb_kx_trace against umb_kerr_trace (1e-13, need_escape, need_time) on whole rays with a
 * disk from the ISCO-like r_in = 2.5 M (1.5 M for a > 0.9) to 20 M: the same end, order,
 * r_hit, outgoing flag, azimuth, time, rmin, escape direction and Mino time. */
static void test_trace(void)
{
    int n = 0, hits = 0, esc = 0, cap = 0;
    double worst = 0.0;
    for (int i = 0; i < 600; i++) {
        const double a = SPINS[i % 5];
        umb_kerr_ray ray;
        if (i % 4 == 3) {
            double v[3] = {2.0 * urand() - 1.0, 2.0 * urand() - 1.0, 2.0 * urand() - 1.0};
            const double nn = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            for (int k = 0; k < 3; k++)
                v[k] /= nn;
            if (umb_kerr_ray_zamo(a, 4.0 + 40.0 * urand(), UMB_PI * urand(), v, &ray) != 0)
                continue;
        } else {
            umb_kerr_ray_distant(a, UMB_PI * urand(), 20.0 * urand() - 10.0, 20.0 * urand() - 10.0,
                                 &ray);
        }
        umb_trace_opts o = tight(1, a > 0.9 ? 1.5 : 2.5, 20.0);
        umb_trace_result x, t;
        umb_kerr_detail dx, dt;
        if (umb_kx_trace(&ray, &o, &x, &dx) != 0)
            continue;
        umb_kerr_trace(&ray, &o, &t, &dt);
        n++;
        CHECK(x.hit == t.hit && x.order == t.order);
        if (x.hit != t.hit || x.order != t.order)
            continue;
        double d = fabs(x.rmin - t.rmin) / t.rmin;
        if (x.hit == UMB_HIT_DISK) {
            hits++;
            CHECK(x.outgoing_at_hit == t.outgoing_at_hit && x.time_valid && t.time_valid);
            d = fmax(d, fabs(x.r_hit - t.r_hit) / t.r_hit);
            d = fmax(d, fabs(remainder(x.hit_azimuth - t.hit_azimuth, 2.0 * UMB_PI)));
            d = fmax(d, fabs(x.t_emit - t.t_emit) / (1.0 + fabs(t.t_emit)));
            d = fmax(d, fabs(x.phi_end - t.phi_end) / t.phi_end);
            CHECK(x.hit_azimuth > -UMB_PI - 1e-15 && x.hit_azimuth <= UMB_PI + 1e-15);
        } else if (x.hit == UMB_HIT_SKY) {
            esc++;
            CHECK(x.dir_valid && t.dir_valid);
            for (int k = 0; k < 3; k++)
                d = fmax(d, 0.1 * fabs(x.dir[k] - t.dir[k])); /* the 1e-8 of the escape test */
            d = fmax(d, fabs(x.phi_end - t.phi_end) / t.phi_end);
        } else {
            cap++;
        }
        CHECK(d < 1e-9);
        worst = fmax(worst, d);
    }
    CHECK(hits > 100 && esc > 100 && cap > 20);
    /* max_steps caps the crossing evaluations: a ray winding 5 times near the critical curve */
    {
        double rlo, rhi, al, be;
        umb_kerr_photon_orbits(0.9, &rlo, &rhi);
        umb_kerr_critical_screen(0.9, 60.0 * DEG, 0.5 * (rlo + rhi), &al, &be);
        umb_kerr_ray ray;
        umb_kerr_ray_distant(0.9, 60.0 * DEG, al * (1.0 + 1e-6), be * (1.0 + 1e-6), &ray);
        umb_trace_opts o = tight(0, 0.0, 0.0);
        umb_trace_result x;
        CHECK(umb_kx_trace(&ray, &o, &x, NULL) == 0 && x.hit == UMB_HIT_SKY && x.order >= 4);
        o.max_steps = 3;
        CHECK(umb_kx_trace(&ray, &o, &x, NULL) == 0 && x.hit == UMB_HIT_UNRESOLVED);
    }
    printf("umb_kx_trace against umb_kerr_trace: %d rays (%d disk hits, %d escapes, %d captures), "
           "worst difference %.2g\n",
           n, hits, esc, cap, worst);
}

/* ---------------------------------------------------------------------------------------- */
/* a -> 0                                                                                    */

static void schw_from_screen(double th, double alpha, double beta, umb_ray *sr)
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

static void test_schwarzschild_limit(void)
{
    double worst_r = 0.0, worst_t = 0.0, worst_phi = 0.0, worst_cont = 0.0;
    int n = 0;
    for (int i = 0; i < 200; i++) {
        const double th = (5.0 + 170.0 * urand()) * DEG;
        const double alpha = 16.0 * urand() - 8.0, beta = 16.0 * urand() - 8.0;
        umb_kerr_ray ray;
        umb_kerr_ray_distant(0.0, th, alpha, beta, &ray);
        umb_kx_orbit o;
        CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI | UMB_KX_TIME) == 0);
        umb_ray sr;
        schw_from_screen(th, alpha, beta, &sr);
        for (int k = 0; k < 3; k++) {
            double s, r, phi, t;
            if (!umb_kx_crossing(&o, k, &s, &r, &phi, &t))
                break;
            umb_trace_opts oa = {UMB_INTEGRATOR_ANALYTIC, 1e-12, 0.002, 100000, 1, r * (1.0 - 1e-9),
                                 r * (1.0 + 1e-9),        1,     40.0,  1};
            umb_trace_result res;
            umb_trace(&sr, &oa, &res);
            CHECK(res.hit == UMB_HIT_DISK && res.order == k);
            if (res.hit != UMB_HIT_DISK)
                continue;
            CHECK_NEAR(r, res.r_hit, 1e-12 * r);
            CHECK(umb_kx_outgoing(&o, s) == res.outgoing_at_hit);
            CHECK_NEAR(t, res.t_emit, 1e-10 * (1.0 + fabs(t)));
            const double dphi = remainder(phi - res.hit_azimuth, 2.0 * UMB_PI);
            CHECK(fabs(dphi) < 1e-11);
            worst_r = fmax(worst_r, fabs(r / res.r_hit - 1.0));
            worst_t = fmax(worst_t, fabs(t - res.t_emit) / (1.0 + fabs(t)));
            worst_phi = fmax(worst_phi, fabs(dphi));
            n++;
            /* continuity: a small spin moves everything by O(a) (frame dragging, ~2 a / r per
             * unit Mino time), linearly and with no floor of cancellation: the response per
             * unit a is the same at a = 1e-6 and 1e-9 (to 1%, the quadratic term being 1e-6
             * of it, plus the rounding of the a = 0 values, up to ~1e-11 over a = 1e-9), and
             * bounded (below 1e3: it grows near the critical curve with the winding) */
            double resp[2];
            for (int e = 0; e < 2; e++) {
                const double as = e == 0 ? 1e-6 : 1e-9;
                umb_kerr_ray rs;
                umb_kerr_ray_distant(as, th, alpha, beta, &rs);
                umb_kx_orbit os;
                double s2, r2, phi2, t2;
                CHECK(umb_kx_orbit_init(&os, &rs, UMB_KX_PHI | UMB_KX_TIME) == 0);
                CHECK(umb_kx_crossing(&os, k, &s2, &r2, &phi2, &t2) == 1);
                resp[e] = fmax(fabs(r2 - r) / r, fmax(fabs(remainder(phi2 - phi, 2.0 * UMB_PI)),
                                                      fabs(t2 - t) / (1.0 + fabs(t)))) /
                          as;
            }
            CHECK(resp[0] < 1e3);
            CHECK_NEAR(resp[1], resp[0], 0.01 * resp[0] + 1e-2);
            const double d = resp[0];
            worst_cont = fmax(worst_cont, d);
        }
    }
    CHECK(n > 200);
    printf("a = 0 against the Schwarzschild closed form: %d crossings, worst relative r %.2g, "
           "|dphi| %.2g, |dt|/(1+|t|) %.2g; a = 1e-6, 1e-9 move them linearly, by at most "
           "%.3g a\n",
           n, worst_r, worst_phi, worst_t, worst_cont);
}

/* ---------------------------------------------------------------------------------------- */
/* Cost                                                                                      */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void report_cost(void)
{
    enum { N = 20000 };
    static umb_kerr_ray rays[64];
    for (int i = 0; i < 64; i++)
        umb_kerr_ray_distant(0.9, 60.0 * DEG, 16.0 * urand() - 8.0, 16.0 * urand() - 8.0, &rays[i]);
    double sink = 0.0;
    const double t0 = now();
    umb_kx_orbit o;
    for (int i = 0; i < N; i++) {
        umb_kx_orbit_init(&o, &rays[i % 64], 0);
        sink += o.sigma_end;
    }
    const double t1 = now();
    long nc = 0;
    for (int i = 0; i < N; i++) {
        umb_kx_orbit_init(&o, &rays[i % 64], 0);
        double s, r;
        if (umb_kx_crossing(&o, 0, &s, &r, NULL, NULL))
            sink += r, nc++;
    }
    const double t2 = now();
    for (int i = 0; i < N; i++) {
        umb_kx_orbit_init(&o, &rays[i % 64], UMB_KX_PHI | UMB_KX_TIME);
        double s, r, phi, t;
        if (umb_kx_crossing(&o, 0, &s, &r, &phi, &t))
            sink += r + phi + t;
    }
    const double t3 = now();
    CHECK(isfinite(sink));
    printf("cost (a = 0.9, one core): set-up %.2f us, + first crossing r %.2f us, + the phi and t "
           "constants and the crossing's phi and t %.2f us (%ld of %d rays cross)\n",
           (t1 - t0) / N * 1e6, (t2 - t1 - (t1 - t0)) / N * 1e6, (t3 - t2 - (t2 - t1)) / N * 1e6,
           nc, N);
}

/* The shortcuts the trace takes must not change what it reports: phi and the escape direction
 * are the same whether or not the time is asked for (the two share the start's and the hit's
 * horizon integrals), and the escape's azimuth (taken from the start's radial integral by
 * oddness, with one Jacobi evaluation for theta and phi) equals umb_kx_phi at the end. */
static void test_time_leaves_phi(void)
{
    double worst_esc = 0.0;
    int n_disk = 0, n_sky = 0;
    for (int is = 0; is < 5; is++)
        for (int k = 0; k < 400; k++) {
            const double a = SPINS[is];
            umb_kerr_ray ray;
            if (k % 2 == 0) {
                const double th = (5.0 + 85.0 * urand()) * DEG;
                if (umb_kerr_ray_distant(a, th, 30.0 * (urand() - 0.5), 30.0 * (urand() - 0.5),
                                         &ray) != 0)
                    continue;
            } else {
                const double ct = 2.0 * urand() - 1.0, ph = 2.0 * UMB_PI * urand();
                const double st = sqrt(1.0 - ct * ct);
                const double n[3] = {st * cos(ph), st * sin(ph), ct};
                if (umb_kerr_ray_zamo(a, 6.0 + 40.0 * urand(), (20.0 + 70.0 * urand()) * DEG, n,
                                      &ray) != 0)
                    continue;
            }
            umb_trace_opts opts = {0};
            opts.max_steps = 1000, opts.disk = 1, opts.r_in = umb_kerr_horizon(a) + 0.5;
            opts.r_out = 20.0, opts.need_escape = 1;
            umb_trace_result r0, r1;
            if (umb_kx_trace(&ray, &opts, &r0, NULL) != 0)
                continue;
            opts.need_time = 1;
            CHECK(umb_kx_trace(&ray, &opts, &r1, NULL) == 0);
            CHECK(r0.hit == r1.hit && r0.order == r1.order);
            if (r0.hit == UMB_HIT_DISK) {
                n_disk++;
                CHECK(r0.r_hit == r1.r_hit && r0.hit_azimuth == r1.hit_azimuth);
            }
            if (r0.hit == UMB_HIT_SKY) {
                n_sky++;
                for (int c = 0; c < 3; c++)
                    CHECK(r0.dir[c] == r1.dir[c]);
                umb_kx_orbit o;
                CHECK(umb_kx_orbit_init(&o, &ray, UMB_KX_PHI) == 0);
                double th, ph;
                CHECK(umb_kx_escape_direction(&o, &th, &ph) == 0);
                const double e = fabs(remainder(ph - umb_kx_phi(&o, o.sigma_end), 2.0 * UMB_PI));
                worst_esc = fmax(worst_esc, e / fmax(1.0, fabs(ph)));
            }
        }
    printf("time on/off: %d disk hits, %d escapes identical; escape phi against umb_kx_phi %.1e\n",
           n_disk, n_sky, worst_esc);
    CHECK(n_disk > 100 && n_sky > 100);
    CHECK(worst_esc < 1e-12);
}

int main(void)
{
    test_roots();
    test_angular_roots();
    test_against_tracer();
    test_coverage();
    test_trace();
    test_time_leaves_phi();
    test_schwarzschild_limit();
    report_cost();
    CHECK_DONE();
}
