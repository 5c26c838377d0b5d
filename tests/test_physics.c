/*
 * test_physics.c - the physics functions against known values.
 *
 * Every reference here is computed independently of the code under test: closed forms, direct
 * quadrature of the orbit integral, or published values (with the source named).
 */
#include <math.h>
#include <string.h>

#include "check.h"
#include "physics/blackbody.h"
#include "physics/colour.h"
#include "physics/constants.h"
#include "physics/disk.h"
#include "physics/geodesic.h"
#include "physics/isco.h"
#include "physics/schwarzschild.h"

/* A ray from infinity in the plane spanned by ex, ey. */
static umb_ray ray_from_infinity(double b, const double ex[3], const double ey[3])
{
    umb_ray r;
    memcpy(r.ex, ex, sizeof r.ex);
    memcpy(r.ey, ey, sizeof r.ey);
    r.u0 = 0.0;
    r.w0 = 1.0 / b;
    r.b = b;
    r.radial = 0;
    return r;
}

static umb_trace_opts opts(umb_integrator m, int disk)
{
    umb_trace_opts o = {m, 1e-11, 0.002, 1000000, disk, 6.0, 1000.0, 1, 40.0, 0}; /* default tol */
    return o;
}

/* phi(u) = integral_0^u du / sqrt(1/b^2 - u^2 (1 - 2u)) for a ray from infinity before its
 * periapsis: composite Gauss-Legendre (8 points) on 4096 panels. */
static double orbit_angle(double b, double u)
{
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363};
    static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763};
    const int panels = 4096;
    double sum = 0.0;
    for (int p = 0; p < panels; p++) {
        const double a = u * p / panels, c = u * (p + 1) / panels;
        const double m = 0.5 * (a + c), h = 0.5 * (c - a);
        for (int k = 0; k < 4; k++)
            for (int s = -1; s <= 1; s += 2) {
                const double uu = m + s * h * x[k];
                sum += h * w[k] / sqrt(1.0 / (b * b) - uu * uu * (1.0 - 2.0 * uu));
            }
    }
    return sum;
}

/* Independent disk-hit radius of a ray from infinity whose first crossing is at phi = pi/2. */
static double crossing_radius(double b)
{
    double lo = 1e-9, hi = 1.0 / umb_schw_periapsis(b) * (1.0 - 1e-9);
    for (int i = 0; i < 80; i++) {
        const double mid = 0.5 * (lo + hi);
        if (orbit_angle(b, mid) < 0.5 * UMB_PI)
            lo = mid;
        else
            hi = mid;
    }
    return 1.0 / (0.5 * (lo + hi));
}

static void test_constants(void)
{
    CHECK_NEAR(UMB_SCHW_B_CRIT, sqrt(27.0), 1e-15);
    /* ISCO (Bardeen, Press and Teukolsky 1972): 6 at a = 0; reference values at other spins
     * from the same formula evaluated independently (physics notes). */
    CHECK_NEAR(umb_isco_radius(0.0), 6.0, 1e-14);
    CHECK_NEAR(umb_isco_radius(0.0), UMB_SCHW_ISCO, 1e-14);
    CHECK_NEAR(umb_isco_radius(0.5), 4.2330, 1e-4);
    CHECK_NEAR(umb_isco_radius(-0.5), 7.5546, 1e-4);
    CHECK_NEAR(umb_isco_radius(0.998), 1.23697, 1e-5);
    CHECK_NEAR(umb_isco_radius(1.0), 1.0, 1e-12);
    CHECK_NEAR(umb_isco_radius(-1.0), 9.0, 1e-12);
    CHECK_NEAR(umb_schw_periapsis(sqrt(27.0) + 1e-12), 3.0, 1e-5);
    CHECK_NEAR(umb_schw_periapsis(1e6), 1e6 - 1.0, 1e-3); /* r_p = b - 1 - ... for large b */
    /* the periapsis is a root of r^3 - b^2 r + 2 b^2 */
    const double rp = umb_schw_periapsis(7.0);
    CHECK_NEAR(rp * rp * rp - 49.0 * rp + 98.0, 0.0, 1e-9);
    /* ISCO energy: 1 - E = 0.057191 radiative efficiency (Novikov and Thorne 1973) */
    CHECK_NEAR(1.0 - umb_schw_circular_energy(6.0), 0.0571909584, 1e-9);
}

static void test_shadow(void)
{
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
    for (int m = 0; m < 2; m++) {
        const umb_trace_opts o = opts((umb_integrator)m, 0);
        const double db[] = {1e-1, 1e-2, 1e-3, 1e-4, 1e-6};
        for (int i = 0; i < 5; i++) {
            umb_ray in = ray_from_infinity(sqrt(27.0) - db[i], ex, ey);
            umb_ray out = ray_from_infinity(sqrt(27.0) + db[i], ex, ey);
            umb_trace_result ri, ro;
            umb_trace(&in, &o, &ri);
            umb_trace(&out, &o, &ro);
            CHECK(ri.hit == UMB_HIT_HORIZON);
            CHECK(ro.hit == UMB_HIT_SKY);
            CHECK_NEAR(ri.rmin, 2.0, 0.0);
            CHECK(ro.rmin > 3.0);
        }
        /* far from critical: b = 1 and b = 100 */
        umb_ray a = ray_from_infinity(1.0, ex, ey), c = ray_from_infinity(100.0, ex, ey);
        umb_trace_result ra, rc;
        umb_trace(&a, &o, &ra);
        umb_trace(&c, &o, &rc);
        CHECK(ra.hit == UMB_HIT_HORIZON);
        CHECK(rc.hit == UMB_HIT_SKY);
    }
}

static void test_deflection(void)
{
    /* Total bending for a source and observer at infinity (Darwin 1959; values of the
     * elliptic-integral form): the backward ray leaves at phi_end = pi + delta. */
    const double b[3] = {5.3, 6.0, 10.0}, delta[3] = {3.557938, 1.719388, 0.590396};
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
    for (int m = 0; m < 2; m++)
        for (int i = 0; i < 3; i++) {
            umb_ray r = ray_from_infinity(b[i], ex, ey);
            umb_trace_opts o = opts((umb_integrator)m, 0);
            umb_trace_result res;
            umb_trace(&r, &o, &res);
            CHECK(res.hit == UMB_HIT_SKY && res.dir_valid);
            CHECK_NEAR(res.phi_end - UMB_PI, delta[i], 1e-6); /* table has 6 decimals */
            CHECK_NEAR(atan2(res.dir[1], res.dir[0]), atan2(sin(UMB_PI + delta[i]),
                                                            cos(UMB_PI + delta[i])), 1e-6);
            CHECK_NEAR(res.rmin, umb_schw_periapsis(b[i]), 1e-12);
            CHECK(res.drift < 1e-7);
        }
}

/* g and delta for a Schwarzschild ray of lambda = L_z/E and b = L/E (E = 1, camera at infinity). */
static double schw_g(const umb_disk *d, double r, double lambda, double b, int outgoing,
                     double *delta)
{
    const umb_disk_photon p = {1.0, lambda, b * b, 1.0};
    return umb_disk_redshift(d, r, &p, outgoing, delta);
}

static void test_disk_hits(void)
{
    /* Face-on observer on +z: ex = z, the first crossing is at phi = pi/2 exactly. */
    const double ex[3] = {0, 0, 1}, ey[3] = {1, 0, 0};
    const double bs[3] = {7.0, 10.0, 15.0};
    umb_disk d;
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_NOVIKOV_THORNE, 6.0, 1000.0, 1e4) == 0);
    for (int i = 0; i < 3; i++) {
        const double want = crossing_radius(bs[i]);
        for (int m = 0; m < 2; m++) {
            umb_ray r = ray_from_infinity(bs[i], ex, ey);
            umb_trace_opts o = opts((umb_integrator)m, 1);
            umb_trace_result res;
            umb_trace(&r, &o, &res);
            CHECK(res.hit == UMB_HIT_DISK);
            CHECK(res.order == 0);
            /* the requirement: disk-hit radius right to 1e-6 M at the default tolerance */
            CHECK_NEAR(res.r_hit, want, 1e-6);
            CHECK_NEAR(res.phi_end, 0.5 * UMB_PI, 1e-15);
            /* face-on, lambda = 0: g = 1/u^t = sqrt(1 - 3/r) (Cunningham 1975) */
            double delta;
            const double g = schw_g(&d, res.r_hit, 0.0, bs[i], !res.outgoing_at_hit, &delta);
            CHECK_NEAR(g, sqrt(1.0 - 3.0 / want), 1e-7);
            /* g = delta sqrt(1 - 2/r) at a = 0 */
            CHECK_NEAR(g, delta * sqrt(1.0 - 2.0 / res.r_hit), 1e-12);
        }
    }
    /* At the ISCO face-on: g = 1/sqrt(2). */
    double delta;
    CHECK_NEAR(schw_g(&d, 6.0, 0.0, 7.0, 1, &delta), 1.0 / sqrt(2.0), 1e-15);
    /* Edge of a circular orbit with lambda != 0: g = 1 / (u^t (1 - Omega lambda)). */
    const double r = 10.0, lam = -4.0;
    CHECK_NEAR(schw_g(&d, r, lam, 8.0, 1, &delta), sqrt(1.0 - 3.0 / r) / (1.0 - pow(r, -1.5) * lam),
               1e-14);
    /* Inside the ISCO the plunging gas has u^r < 0; at the ISCO itself the plunge matches the
     * circular orbit. */
    double d_in, d_out;
    CHECK_NEAR(schw_g(&d, 6.0 - 1e-9, 2.0, 8.0, 1, &d_in), schw_g(&d, 6.0, 2.0, 8.0, 1, &d_out),
               1e-6);
}

/* G = integral of b / ((1 + b w) w) du from u0 to u (before the periapsis), w = du/dphi. */
static double time_integral(double b, double u0, double u)
{
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363};
    static const double wt[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                 0.1012285362903763};
    const int panels = 4096;
    double sum = 0.0;
    for (int p = 0; p < panels; p++) {
        const double a = u0 + (u - u0) * p / panels, c = u0 + (u - u0) * (p + 1) / panels;
        const double m = 0.5 * (a + c), h = 0.5 * (c - a);
        for (int k = 0; k < 4; k++)
            for (int s = -1; s <= 1; s += 2) {
                const double uu = m + s * h * x[k];
                const double w = sqrt(1.0 / (b * b) - uu * uu * (1.0 - 2.0 * uu));
                sum += h * wt[k] * b / ((1.0 + b * w) * w);
            }
    }
    return sum;
}

static double tortoise(double r)
{
    return r + 2.0 * log(r / 2.0 - 1.0);
}

static void test_emission_time(void)
{
    /* The coordinate time of flight to a face-on disk hit, against a direct quadrature of
     * dt + dr_* over u, for a start at infinity and at r = 30 (b chosen so that the hit comes
     * before the periapsis, where the quadrature over u is single-valued). */
    const double ex[3] = {0, 0, 1}, ey[3] = {1, 0, 0};
    for (int m = 0; m < 4; m++)
        for (int start = 0; start < 2; start++) {
            if (m == UMB_INTEGRATOR_SEED && start)
                continue; /* the seed's 125 steps run out on the way in from 30 M */
            const double b = start ? 8.0 : 10.0;
            umb_ray r = ray_from_infinity(b, ex, ey);
            if (start) {
                r.u0 = 1.0 / 30.0;
                r.w0 = sqrt(1.0 / (b * b) - r.u0 * r.u0 * (1.0 - 2.0 * r.u0));
            }
            umb_trace_opts o = opts((umb_integrator)m, 1);
            o.need_time = 1;
            umb_trace_result res;
            umb_trace(&r, &o, &res);
            CHECK(res.hit == UMB_HIT_DISK && res.time_valid && !res.outgoing_at_hit);
            const double G = time_integral(b, r.u0, 1.0 / res.r_hit);
            double t = G - tortoise(res.r_hit);
            if (start)
                t += tortoise(30.0);
            /* The seed: first order, a crossing on a chord, and a start on the unbent line at
             * r = 40, on an orbit of slightly different b: 0.23 M off here, 0.15 M of it from
             * the start (the same update with steps of 0.01 M is 0.15 M off from 40 M and
             * 7e-4 M off from 400 M). */
            if (m == UMB_INTEGRATOR_SEED)
                CHECK_NEAR(-res.t_emit, t, 0.5);
            else
                CHECK_NEAR(-res.t_emit, t, 1e-6 * fabs(t) + 1e-6);
            if (start) /* longer than the straight chord: the Shapiro delay is positive */
                CHECK(-res.t_emit > sqrt(30.0 * 30.0 + res.r_hit * res.r_hit) - 1e-9);
        }
    /* no time asked, none given */
    umb_ray r = ray_from_infinity(10.0, ex, ey);
    umb_trace_opts o = opts(UMB_INTEGRATOR_DOPRI5, 1);
    umb_trace_result res;
    umb_trace(&r, &o, &res);
    CHECK(!res.time_valid && res.t_emit == 0.0);
}

static void test_hit_azimuth(void)
{
    /* Face-on ray in the plane of ex = z, ey = y: the disk hit (phi = pi/2) is at +y,
     * azimuth pi/2, for every method. */
    const double ex[3] = {0, 0, 1}, ey[3] = {0, 1, 0};
    for (int m = 0; m < 4; m++) {
        umb_ray r = ray_from_infinity(10.0, ex, ey);
        umb_trace_opts o = opts((umb_integrator)m, 1);
        umb_trace_result res;
        umb_trace(&r, &o, &res);
        CHECK(res.hit == UMB_HIT_DISK);
        /* the seed finds the crossing on a straight chord: looser */
        CHECK_NEAR(res.hit_azimuth, 0.5 * UMB_PI, m == UMB_INTEGRATOR_SEED ? 1e-2 : 1e-12);
    }
}

static void test_higher_order(void)
{
    /* A ray just outside the shadow winds around the hole: with no disk its crossing count is
     * the number of angles pi/2 + k pi it sweeps, and grows as b -> sqrt(27). */
    const double ex[3] = {0, 0, 1}, ey[3] = {1, 0, 0};
    umb_trace_opts o = opts(UMB_INTEGRATOR_DOPRI5, 0);
    const double db[3] = {1e-2, 1e-4, 1e-6};
    int last = -1;
    for (int i = 0; i < 3; i++) {
        umb_ray r = ray_from_infinity(sqrt(27.0) + db[i], ex, ey);
        umb_trace_result res;
        umb_trace(&r, &o, &res);
        CHECK(res.hit == UMB_HIT_SKY);
        /* crossings at pi/2 + k pi before phi_end */
        const int want = (int)floor((res.phi_end - 0.5 * UMB_PI) / UMB_PI) + 1;
        CHECK(res.order == want);
        CHECK(res.order >= last);
        last = res.order;
    }
}

static void test_seed_baseline(void)
{
    /* The seed's march is a crude baseline, but a gentle ray must still land roughly right. */
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
    umb_ray r = ray_from_infinity(20.0, ex, ey);
    umb_trace_opts o = opts(UMB_INTEGRATOR_SEED, 0);
    umb_trace_result res;
    umb_trace(&r, &o, &res);
    CHECK(res.hit == UMB_HIT_SKY);
    CHECK(res.steps <= 125 + 1000); /* its 125 steps plus the dopri5 tail */
    /* Its budget cannot cross the disk envelope from far away; from 8 M it reaches the horizon. */
    umb_ray c = ray_from_infinity(2.0, ex, ey);
    c.u0 = 1.0 / 8.0;
    c.w0 = sqrt(1.0 / 4.0 - c.u0 * c.u0 * (1.0 - 2.0 * c.u0)); /* inward, first integral */
    umb_trace(&c, &o, &res);
    CHECK(res.hit == UMB_HIT_HORIZON);
}

static void test_planck(void)
{
    /* Stefan-Boltzmann: integral of pi B_lambda d lambda = sigma T^4 (sigma from h, c, k). */
    const double T = 5800.0;
    double sum = 0.0;
    for (double l = 10.0; l < 1e6; l *= 1.0005)
        sum += UMB_PI * umb_planck(l * sqrt(1.0005), T) * l * (1.0005 - 1.0);
    const double sigma = 2.0 * pow(UMB_PI, 5) * pow(UMB_SI_K, 4) /
                         (15.0 * pow(UMB_SI_C, 2) * pow(UMB_SI_H, 3));
    CHECK_NEAR(sum / (sigma * pow(T, 4)), 1.0, 1e-5);
    CHECK_NEAR(umb_wien_peak_nm(1.0), 2.897771955e6, 1.0);
    /* Underflow to exactly zero, never NaN. */
    CHECK(umb_planck(500.0, 10.0) == 0.0);
    CHECK(umb_planck(500.0, 0.0) == 0.0);
    CHECK(isfinite(umb_planck_log(500.0, 10.0)));
    CHECK(isfinite(umb_planck(360.0, 1e12)));
}

static void test_colour(void)
{
    double xyz[3];
    /* CIE 1931 chromaticity of a 6500 K blackbody with the 5 nm table: (0.313525, 0.323627). */
    umb_blackbody_xyz(6500.0, 0.0, xyz);
    const double s = xyz[0] + xyz[1] + xyz[2];
    CHECK_NEAR(xyz[0] / s, 0.313525, 2e-6);
    CHECK_NEAR(xyz[1] / s, 0.323627, 3e-6);
    /* ln Y is consistent with Y where Y is representable, and finite where it is not. */
    CHECK_NEAR(umb_blackbody_ln_y(6500.0), log(xyz[1]), 1e-12);
    CHECK(isfinite(umb_blackbody_ln_y(10.0)));
    /* auto exposure: scaling by exp(-ln Y) gives Y = 1 even for a 10 K body */
    umb_blackbody_xyz(10.0, -umb_blackbody_ln_y(10.0), xyz);
    CHECK_NEAR(xyz[1], 1.0, 1e-12);
    umb_blackbody_xyz(1e9, -umb_blackbody_ln_y(1e9), xyz);
    CHECK_NEAR(xyz[1], 1.0, 1e-12);
    /* XYZ of the ACES white (x, y) = (0.32168, 0.33767), Y = 1 -> ACEScg (1, 1, 1). */
    const double wx = 0.32168, wy = 0.33767;
    const double white[3] = {wx / wy, 1.0, (1.0 - wx - wy) / wy};
    double rgb[3];
    umb_xyz_to_acescg(white, rgb);
    CHECK_NEAR(rgb[0], 1.0, 1e-5);
    CHECK_NEAR(rgb[1], 1.0, 1e-5);
    CHECK_NEAR(rgb[2], 1.0, 1e-5);
}

/* The tabulated XYZ (ln T grid, Catmull-Rom) against the direct sum, 0.2 K to 1e13 K; each
 * exposure puts the value itself in range, so the comparison is relative. */
static void test_colour_lut(void)
{
    static umb_xyz_lut lut;
    umb_xyz_table t;
    umb_xyz_table_init(&t);
    umb_xyz_lut_init(&lut);
    double worst = 0.0, worst_t = 0.0;
    for (int k = 0; k <= 2000; k++) {
        const double T = exp(log(0.2) + k * (log(1e13) - log(0.2)) / 2000.0);
        const double ln_scale = -umb_blackbody_ln_y(T);
        double a[3], b[3];
        umb_blackbody_xyz_table(&t, T, ln_scale, a);
        umb_blackbody_xyz_lut(&lut, T, ln_scale, b);
        for (int c = 0; c < 3; c++)
            if (a[c] > 1e-200 && fabs(b[c] / a[c] - 1.0) > worst) {
                worst = fabs(b[c] / a[c] - 1.0);
                worst_t = T;
            }
    }
    fprintf(stderr, "colour lut: worst relative error %.2e (at %.3g K)\n", worst, worst_t);
    CHECK(worst < 1e-7);
    double z[3];
    umb_blackbody_xyz_lut(&lut, 0.0, 0.0, z);
    CHECK(z[0] == 0.0 && z[1] == 0.0 && z[2] == 0.0);
}

static void test_flux(void)
{
    umb_disk d;
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_NOVIKOV_THORNE, 6.0, 100.0, 1e4) == 0);
    /* zero at the ISCO, peak at r = 9.551 for a = 0 (Page and Thorne 1974) */
    CHECK(umb_disk_flux(&d, 6.0) == 0.0);
    double best = 0.0, rbest = 0.0;
    for (double r = 6.0; r < 20.0; r += 1e-4) {
        const double f = umb_disk_flux(&d, r);
        if (f > best)
            best = f, rbest = r;
    }
    CHECK_NEAR(rbest, 9.551, 1e-3);
    CHECK_NEAR(umb_disk_temperature(&d, rbest), 1e4, 1e-3);
    /* Large r: Newtonian limit F -> 3/(8 pi r^3)(1 - sqrt(6/r)) up to relativistic terms O(1/r). */
    const double r = 1e8; /* the bracket's O(1) log terms are 1.5/sqrt(r) relative */
    CHECK_NEAR(umb_disk_flux(&d, r) / (3.0 / (8.0 * UMB_PI * r * r * r) * (1.0 - sqrt(6.0 / r))),
               1.0, 1e-3);
    /* Shakura-Sunyaev: T ~ r^-3/4 (1 - sqrt(r_in/r))^1/4, peak at r = (49/36) r_in. */
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_SHAKURA_SUNYAEV, 4.0, 100.0, 5e3) == 0);
    CHECK_NEAR(umb_disk_temperature(&d, 49.0 / 36.0 * 4.0), 5e3, 1e-6);
    const double t20 = umb_disk_temperature(&d, 20.0), t40 = umb_disk_temperature(&d, 40.0);
    CHECK_NEAR(t40 / t20, pow(2.0, -0.75) * pow((1 - sqrt(0.1)) / (1 - sqrt(0.2)), 0.25), 1e-12);
    /* bad edges refused */
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_NOVIKOV_THORNE, 1.5, 100.0, 1e4) != 0);
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_NOVIKOV_THORNE, 10.0, 9.0, 1e4) != 0);
}

int main(void)
{
    test_constants();
    test_shadow();
    test_deflection();
    test_disk_hits();
    test_higher_order();
    test_hit_azimuth();
    test_emission_time();
    test_seed_baseline();
    test_planck();
    test_colour();
    test_colour_lut();
    test_flux();
    CHECK_DONE();
}
