/*
 * test_analytic.c - the closed-form Schwarzschild tracer (src/physics/analytic.c).
 *
 * References, each independent of the code under test:
 *   - published deflections (Darwin 1959 elliptic form; the values in docs/physics notes);
 *   - reference angles computed once with mpmath 1.3 (60 digits) by tanh-sinh quadrature of
 *     phi = int du / sqrt(1/b^2 - u^2 (1 - 2u)) with the roots from mpmath's polyroots and the
 *     turning-point singularity removed by u = u_turn -+ t^2 (script in the comments below);
 *     b is the exact binary double used here, not its decimal print;
 *   - composite Gauss-Legendre quadrature of the same integral, in this file;
 *   - the dopri5 integrator of geodesic.c at tolerance 1e-13, on thousands of seeded rays;
 *   - for the emission time: graded Gauss-Legendre over u of the time of flight, leg by leg,
 *     in this file (the analytic tracer's is kerr_exact.c's closed form at a = 0), geodesic.c's
 *     rk4 at step 5e-4, and the Kerr closed form at a = 1e-9 and 1e-6 (its linear response).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "physics/analytic.h"
#include "physics/constants.h"
#include "physics/geodesic.h"
#include "physics/kerr.h"
#include "physics/kerr_exact.h"
#include "physics/schwarzschild.h"

static umb_trace_opts opts(umb_integrator m, int disk, double r_in, double r_out)
{
    umb_trace_opts o = {m, 1e-13, 0.002, 10000000, disk, r_in, r_out, 1, 40.0, 0};
    return o;
}

/* A ray starting at u0 (0: infinity) with impact parameter b, moving inward (sgn > 0) or
 * outward, its |w0| from the first integral; orbit plane spanned by ex, ey. */
static umb_ray ray_at(double u0, double b, int sgn, const double ex[3], const double ey[3])
{
    umb_ray r;
    memcpy(r.ex, ex, sizeof r.ex);
    memcpy(r.ey, ey, sizeof r.ey);
    r.u0 = u0;
    r.b = b;
    r.w0 = sgn * sqrt(fmax(1.0 / (b * b) - u0 * u0 * (1.0 - 2.0 * u0), 0.0));
    r.radial = 0;
    return r;
}

static const double EX[3] = {1, 0, 0}, EY[3] = {0, 1, 0};
/* face-on: the first equatorial crossing is at phi = pi/2 */
static const double FX[3] = {0, 0, 1}, FY[3] = {1, 0, 0};

/* ---------------------------------------------------------------------------------------- */

static void test_special_functions(void)
{
    /* Carlson (1995), section 3 test values. */
    CHECK_NEAR(umb_carlson_rf(1.0, 2.0, 0.0), 1.3110287771461, 1e-13);
    CHECK_NEAR(umb_carlson_rf(2.0, 3.0, 4.0), 0.58408284167715, 1e-13);
    /* K(m = 1/2) = Gamma(1/4)^2 / (4 sqrt(pi)) (A&S 17.3.?; table 17.1). */
    CHECK_NEAR(umb_carlson_rf(0.0, 0.5, 1.0), 1.8540746773013719, 4e-16);
    /* R_F(x, x, x) = 1/sqrt(x); K(m) ~ ln(4/k') as m -> 1 (A&S 17.3.26). */
    CHECK_NEAR(umb_carlson_rf(4.0, 4.0, 4.0), 0.5, 1e-16);
    const double m1 = 1e-20;
    CHECK_NEAR(umb_carlson_rf(0.0, m1, 1.0), log(4.0 / sqrt(m1)), 1e-15 * 25.0);
    /* sn, cn, dn(0.6 | m = 0.5): mpmath ellipfun at 30 digits. */
    double sn, cn, dn;
    const double k5 = umb_carlson_rf(0.0, 0.5, 1.0);
    umb_jacobi(0.6, 0.5, 0.5, k5, &sn, &cn, &dn);
    CHECK_NEAR(sn, 0.550831128696534419612, 2e-16);
    CHECK_NEAR(cn, 0.834616719014723509524, 2e-16);
    CHECK_NEAR(dn, 0.921027976681192332885, 2e-16);
    /* Quarter period: sn(K) = 1, cn(K) = 0, dn(K) = k'; parity and the 2K shift. */
    umb_jacobi(k5, 0.5, 0.5, k5, &sn, &cn, &dn);
    CHECK_NEAR(sn, 1.0, 1e-16);
    CHECK_NEAR(cn, 0.0, 1e-15);
    CHECK_NEAR(dn, sqrt(0.5), 1e-15);
    double sn2, cn2, dn2;
    umb_jacobi(0.6 + 2.0 * k5, 0.5, 0.5, k5, &sn2, &cn2, &dn2);
    umb_jacobi(0.6, 0.5, 0.5, k5, &sn, &cn, &dn);
    CHECK_NEAR(sn2, -sn, 1e-15);
    CHECK_NEAR(cn2, -cn, 1e-15);
    CHECK_NEAR(dn2, dn, 1e-15);
    umb_jacobi(-0.6, 0.5, 0.5, k5, &sn2, &cn2, &dn2);
    CHECK_NEAR(sn2, -sn, 0.0);
    CHECK_NEAR(cn2, cn, 0.0);
    /* m -> 1: sn -> tanh, cn -> sech (A&S 16.15), with the identities kept to rounding. */
    const double mc = 1e-14, kk = umb_carlson_rf(0.0, mc, 1.0);
    for (double w = 0.1; w < 2.0 * kk; w += 0.37) {
        umb_jacobi(w, 1.0 - mc, mc, kk, &sn, &cn, &dn);
        CHECK_NEAR(sn * sn + cn * cn, 1.0, 4e-16);
        CHECK_NEAR(dn * dn + (1.0 - mc) * sn * sn, 1.0, 4e-16);
        if (w < 5.0) {
            CHECK_NEAR(sn, tanh(w), 1e-12);
            CHECK_NEAR(cn, 1.0 / cosh(w), 1e-12);
        }
    }
}

static void test_reference_deflections(void)
{
    /* Observer and source at infinity: phi_end = pi + delta(b) (physics notes, Darwin 1959). */
    const double b[3] = {5.3, 6.0, 10.0}, delta[3] = {3.557938, 1.719388, 0.590396};
    for (int i = 0; i < 3; i++) {
        umb_ray r = ray_at(0.0, b[i], 1, EX, EY);
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 0, 0, 0);
        umb_trace_result res;
        umb_trace(&r, &o, &res);
        CHECK(res.hit == UMB_HIT_SKY && res.dir_valid);
        CHECK_NEAR(res.phi_end - UMB_PI, delta[i], 5e-7); /* the table's 6 decimals */
        CHECK_NEAR(res.dir[0], cos(res.phi_end), 1e-15);
        CHECK_NEAR(res.dir[1], sin(res.phi_end), 1e-15);
        CHECK_NEAR(res.rmin, umb_schw_periapsis(b[i]), 1e-12);
        CHECK(res.steps <= 3); /* K, start, end: three R_F */
        CHECK(res.drift == 0.0);
    }
    /* Weak field: b = 1e6, mpmath: 4.000011781015109321e-6 (4/b + 15 pi/(4 b^2) + ...). */
    umb_ray r = ray_at(0.0, 1e6, 1, EX, EY);
    umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 0, 0, 0);
    umb_trace_result res;
    umb_trace(&r, &o, &res);
    CHECK_NEAR(res.phi_end - UMB_PI, 4.000011781015109321e-6, 2e-15);
    /* Far past the weak field, still no cancellation: b = 1e12 bends by 4e-12. */
    r = ray_at(0.0, 1e12, 1, EX, EY);
    umb_trace(&r, &o, &res);
    CHECK_NEAR((res.phi_end - UMB_PI) / 4e-12, 1.0, 1e-3);
}

/* mpmath reference, from infinity, b = UMB_SCHW_B_CRIT (the double) + db:
 *   escape (db > 0): phi_end = 2 int_0^u2 du/sqrt(f);  capture (db < 0): int_0^(1/2) du/sqrt(f). */
static void test_near_critical(void)
{
    static const double db[8] = {1e-3, 1e-6, 1e-9, 1e-12, -1e-3, -1e-6, -1e-9, -1e-12};
    static const double ref[8] = {11.297724961598555906, 18.204792662482091629,
                                  25.112546659433320155, 32.020070252394793668,
                                  9.9794230610586147035, 16.887832683280687874,
                                  23.795589045760728761, 30.703398403404931001};
    for (int i = 0; i < 8; i++) {
        const double b = UMB_SCHW_B_CRIT + db[i];
        umb_ray r = ray_at(0.0, b, 1, FX, FY);
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 0, 0, 0);
        umb_trace_result res;
        umb_trace(&r, &o, &res);
        CHECK(res.hit == (db[i] > 0 ? UMB_HIT_SKY : UMB_HIT_HORIZON));
        CHECK_NEAR(res.phi_end, ref[i], 1e-12);
        /* crossings of the face-on orbit at pi/2 + k pi before the end */
        CHECK(res.order == (int)floor((res.phi_end - 0.5 * UMB_PI) / UMB_PI) + 1);
        if (db[i] > 0) {
            CHECK(res.rmin > 3.0 && res.rmin < 3.0 + 3.0 * sqrt(db[i])); /* r_p - 3 ~ sqrt(db) */
        }
        /* The numerical path agrees on the class (the winding amplifies its error, not ours). */
        o.method = UMB_INTEGRATOR_DOPRI5;
        umb_trace_result num;
        umb_trace(&r, &o, &num);
        CHECK(num.hit == res.hit);
        if (fabs(db[i]) >= 1e-6 && db[i] > 0)
            CHECK_NEAR(num.phi_end, res.phi_end, 1e-5);
        /* A disk through the photon sphere catches every winding ray at the first crossing
         * inside it, at the same radius for both methods. */
        umb_trace_opts od = opts(UMB_INTEGRATOR_ANALYTIC, 1, 2.0, 3.5);
        umb_trace(&r, &od, &res);
        od.method = UMB_INTEGRATOR_DOPRI5;
        umb_trace(&r, &od, &num);
        CHECK(res.hit == UMB_HIT_DISK && num.hit == UMB_HIT_DISK);
        CHECK(res.order == num.order);
        CHECK_NEAR(res.r_hit, num.r_hit, 1e-9 * res.r_hit);
        CHECK(res.drift < 1e-12);
    }
}

/* mpmath references for cameras at finite radius, (u0, b, direction): phi_end. */
static void test_inside_photon_sphere(void)
{
    const double B = UMB_SCHW_B_CRIT;
    static const struct {
        double u0, db_or_b;
        int rel_crit, sgn, hit;
        double phi;
    } cases[] = {
        {0.4, 5.3, 0, -1, UMB_HIT_HORIZON, 3.1677238950168584266},  /* trapped, b > b_c */
        {0.4, 5.0, 0, -1, UMB_HIT_SKY, 3.8835630400368082744},      /* out, b < b_c */
        {0.4, 5.0, 0, 1, UMB_HIT_HORIZON, 0.74353079357290233924},  /* in */
        {1.0 / 3.5, 5.3, 0, 1, UMB_HIT_SKY, 4.0229158975180342177}, /* r = 3.5, periapsis */
        {1.0 / 3.5, 5.3, 0, -1, UMB_HIT_SKY, 2.6766147985314121497},
        {0.4, 1e-9, 1, -1, UMB_HIT_HORIZON, 21.647788752170514167}, /* trapped, winds */
        {0.4, -1e-9, 1, -1, UMB_HIT_SKY, 22.964746933454712231},    /* escapes, winds */
        {0.4, 1e-6, 1, 1, UMB_HIT_HORIZON, 0.83084263303931496949},
        {1.0 / 2.001, 5.0, 0, -1, UMB_HIT_SKY, 4.6258434818363584724}, /* r = 2.001 */
        {1.0 / 2.001, 1.0, 0, -1, UMB_HIT_SKY, 0.50507304962393931948},
        {1e-6, 1e-9, 1, 1, UMB_HIT_SKY, 25.112541463280896425}, /* r = 1e6 */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const double b = cases[i].rel_crit ? B + cases[i].db_or_b : cases[i].db_or_b;
        umb_ray r = ray_at(cases[i].u0, b, cases[i].sgn, EX, EY);
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 0, 0, 0);
        umb_trace_result res;
        umb_trace(&r, &o, &res);
        CHECK(res.hit == (umb_hit)cases[i].hit);
        CHECK_NEAR(res.phi_end, cases[i].phi, 2e-14 * (1.0 + cases[i].phi));
        if (res.hit == UMB_HIT_HORIZON)
            CHECK(res.rmin == 2.0);
        else
            CHECK(res.rmin <= 1.0 / cases[i].u0 && res.rmin > 2.0);
        o.method = UMB_INTEGRATOR_DOPRI5;
        umb_trace_result num;
        umb_trace(&r, &o, &num);
        CHECK(num.hit == res.hit);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* An independent disk-crossing radius: Gauss-Legendre on phi(u) = int_0^u du / sqrt(f). */

static double orbit_angle(double b, double u)
{
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363};
    static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763};
    const int panels = 2048;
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

static void test_disk_radius(void)
{
    const double bs[3] = {7.0, 10.0, 15.0};
    for (int i = 0; i < 3; i++) {
        double lo = 1e-9, hi = 1.0 / umb_schw_periapsis(bs[i]) * (1.0 - 1e-9);
        for (int it = 0; it < 60; it++) {
            const double mid = 0.5 * (lo + hi);
            if (orbit_angle(bs[i], mid) < 0.5 * UMB_PI)
                lo = mid;
            else
                hi = mid;
        }
        const double want = 2.0 / (lo + hi);
        umb_ray r = ray_at(0.0, bs[i], 1, FX, FY);
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 1, 6.0, 1000.0);
        umb_trace_result res;
        umb_trace(&r, &o, &res);
        CHECK(res.hit == UMB_HIT_DISK && res.order == 0 && !res.outgoing_at_hit);
        CHECK_NEAR(res.r_hit, want, 1e-9 * want);
        CHECK_NEAR(res.phi_end, 0.5 * UMB_PI, 1e-15);
        CHECK(res.drift < 1e-13);
        CHECK(res.steps <= 4); /* K, start, end, one crossing */
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Thousands of seeded rays against dopri5 at 1e-13. */

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double urand(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17; /* xorshift64 (Marsaglia 2003) */
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static void random_unit(double v[3])
{
    const double z = 2.0 * urand() - 1.0, p = 2.0 * UMB_PI * urand(), s = sqrt(1.0 - z * z);
    v[0] = s * cos(p), v[1] = s * sin(p), v[2] = z;
}

/* As camera.c: a static observer at r sees the ray at angle acos(cos_out) from the outward
 * radial; b = r sin / sqrt(1 - 2/r), w0 = -u0 sqrt(1 - 2/r) cot (distant: u0 = 0, w0 = 1/b). */
static umb_ray random_ray(double r, double cos_out, double b_distant)
{
    umb_ray ray;
    double t[3];
    random_unit(ray.ex);
    random_unit(t);
    const double d = t[0] * ray.ex[0] + t[1] * ray.ex[1] + t[2] * ray.ex[2];
    double n = 0.0;
    for (int i = 0; i < 3; i++)
        t[i] -= d * ray.ex[i], n += t[i] * t[i];
    n = sqrt(n);
    for (int i = 0; i < 3; i++)
        ray.ey[i] = t[i] / n;
    ray.radial = 0;
    if (b_distant > 0.0) {
        ray.u0 = 0.0, ray.b = b_distant, ray.w0 = 1.0 / b_distant;
        return ray;
    }
    const double tn = sqrt(1.0 - cos_out * cos_out), lapse = sqrt(1.0 - 2.0 / r);
    ray.u0 = 1.0 / r;
    ray.b = r * tn / lapse;
    ray.w0 = -ray.u0 * lapse * cos_out / tn;
    return ray;
}

static void test_random_against_dopri5(void)
{
    const int n = 6000;
    int compared = 0, class_diff = 0, hits[3] = {0, 0, 0};
    double worst_r = 0.0, worst_dir = 0.0;
    long analytic_evals = 0;
    for (int i = 0; i < n; i++) {
        umb_ray ray;
        const int kind = i % 3;
        if (kind == 0)
            ray = random_ray(0.0, 0.0, 0.5 + 30.0 * urand());
        else if (kind == 1) /* r log-uniform in [2.01, 1e6] */
            ray = random_ray(exp(log(2.01) + urand() * (log(1e6) - log(2.01))), 2 * urand() - 1, 0);
        else /* near and inside the photon sphere */
            ray = random_ray(2.01 + 1.5 * urand(), 2 * urand() - 1, 0);
        const int disk = i % 2;
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, disk, 2.0 + 4.0 * urand(),
                                20.0 + 1000.0 * urand());
        umb_trace_result a, d;
        umb_trace(&ray, &o, &a);
        o.method = UMB_INTEGRATOR_DOPRI5;
        umb_trace(&ray, &o, &d);
        analytic_evals += a.steps;
        CHECK(isfinite(a.phi_end) && isfinite(a.rmin) && a.hit != UMB_HIT_UNRESOLVED);
        const int near_crit = fabs(ray.b - UMB_SCHW_B_CRIT) < 1e-9;
        if (a.hit != d.hit || a.order != d.order || a.outgoing_at_hit != d.outgoing_at_hit) {
            if (!near_crit) {
                class_diff++;
                fprintf(stderr, "ray %d: b=%.17g u0=%.17g w0=%.17g hit %d/%d order %d/%d\n", i,
                        ray.b, ray.u0, ray.w0, a.hit, d.hit, a.order, d.order);
            }
            continue;
        }
        compared++;
        hits[a.hit]++;
        if (a.hit == UMB_HIT_DISK) {
            worst_r = fmax(worst_r, fabs(a.r_hit - d.r_hit) / a.r_hit);
            CHECK(a.drift < 1e-12);
        }
        if (a.hit == UMB_HIT_SKY) {
            /* dopri5's own error: its absolute tolerance is ~1e-13 in u whatever b is (so
             * ~1e-13 b relative), and near the photon sphere errors grow like e^(phi - pi). */
            const double allow = 1e-10 * exp(fmax(0.0, a.phi_end - UMB_PI)) + 1e-13 * ray.b;
            worst_dir = fmax(worst_dir, fabs(a.phi_end - d.phi_end) / allow);
        }
        if (a.hit != UMB_HIT_HORIZON)
            CHECK_NEAR(a.rmin, d.rmin, 1e-9 * a.rmin);
        else
            CHECK(a.rmin == 2.0 && d.rmin == 2.0);
    }
    CHECK(class_diff == 0);
    CHECK(compared > n - 10);
    CHECK(hits[0] > 500 && hits[1] > 500 && hits[2] > 500);
    CHECK(worst_r < 1e-9);
    CHECK(worst_dir < 1.0);
    CHECK(analytic_evals < 6L * n); /* a few special-function calls per ray */
    printf("random: %d compared (sky %d, disk %d, horizon %d); worst r_hit rel diff %.3g, "
           "worst direction diff / allowance %.3g, %.2f evaluations per ray\n",
           compared, hits[0], hits[1], hits[2], worst_r, worst_dir,
           (double)analytic_evals / n);
}

/* ---------------------------------------------------------------------------------------- */
/* An independent emission time: quadrature over u, leg by leg.                              */

/* On a leg moving in (s = +1) or out (s = -1), T = t + s r_* has
 * |dT/du| = b / ((1 + b sqrt f) sqrt f), f = 2u^3 - u^2 + 1/b^2 = (du/dphi)^2. A leg that ends
 * at (or before) a turning point u_t, a root of f, is mapped by u = u_t - (u_t - lo) om^2 with
 * f = (u - u_t) Q(u) by synthetic division, so the 1/sqrt(f) leaves the integrand exactly. Near
 * the critical b the other root of the pair (or, for b < sqrt 27, the near-zero minimum of f at
 * u = 1/3) makes the integrand a narrow peak ~1/sqrt(gap + x^2): the panels are graded
 * geometrically toward it (8-point Gauss-Legendre on each). There f and Q are small
 * differences of O(1) terms: near u = 1/3 both are written around it,
 * f(1/3 + x) = c + x^2 (1 + 2x), c = 1/b^2 - 1/27 = -(b^2 - 27)/(27 b^2) with b^2 - 27 by one
 * fma, and Q = (x + x_t) + 2 (x^2 + x x_t + x_t^2), so that they keep their relative
 * precision; away from it (where that form would cancel instead) as they are. */
static double f_orbit(double b, double u)
{
    const double x = u - 1.0 / 3.0;
    if (fabs(x) > 0.1)
        return 1.0 / (b * b) - u * u * (1.0 - 2.0 * u);
    const double c = -fma(b, b, -27.0) / (27.0 * b * b);
    return c + x * x * (1.0 + 2.0 * x);
}

/* f / (u - u_t) for a root u_t = 1/3 + x_t */
static double f_quotient(double u, double ut, double xt)
{
    if (fabs(xt) > 0.1)
        return (2.0 * u + 2.0 * ut - 1.0) * u + ut * (2.0 * ut - 1.0);
    const double x = u - 1.0 / 3.0;
    return (x + xt) + 2.0 * (x * x + x * xt + xt * xt);
}

typedef struct {
    double b, lo, ut, span, xt, u_end;
} leg;

/* |dT/dom| (turning-point map, om in (0, 1]) or |dT/du| (no turning point) */
static double leg_integrand(const leg *l, double x)
{
    if (l->ut != 0.0) {
        const double mq = fabs(f_quotient(l->ut - l->span * x * x, l->ut, l->xt));
        const double sf = x * sqrt(fabs(l->span) * mq);
        return l->b / (1.0 + l->b * sf) * 2.0 * sqrt(fabs(l->span) / mq);
    }
    const double sf = sqrt(f_orbit(l->b, x));
    return l->b / ((1.0 + l->b * sf) * sf);
}

/* int over [c, far] (either order; the result is the integral from min to max) with panels
 * graded geometrically toward c, down to 1e-15 of the span, the rest one panel */
static double graded(const leg *l, double c, double far)
{
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363};
    static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763};
    const double span = far - c;
    if (span == 0.0)
        return 0.0;
    double sum = 0.0, hi = 1.0;
    for (int k = 0; hi > 0.0; k++) {
        const double lo = hi > 1e-15 ? 0.85 * hi : 0.0;
        const double m = c + span * 0.5 * (hi + lo), h = 0.5 * span * (hi - lo);
        for (int i = 0; i < 8; i++)
            sum += fabs(h) * w[i % 4] * leg_integrand(l, m + (i < 4 ? -1.0 : 1.0) * h * x[i % 4]);
        hi = lo;
    }
    return sum;
}

/* int |dT| over the leg from lo toward u_t (ut = 0: no turning point) up to u_end */
static double leg_quadrature(double b, double lo, double ut, double u_end)
{
    leg l = {b, lo, ut, ut - lo, ut - 1.0 / 3.0, u_end};
    if (ut != 0.0) {
        /* om from 1 (u = lo) down to om_end (u = u_end); the peak is at om = 0 */
        const double om_end = sqrt(fmax(0.0, (ut - u_end) / (ut - lo)));
        return om_end > 0.0 ? graded(&l, om_end, 1.0) : graded(&l, 0.0, 1.0);
    }
    const double a = fmin(lo, u_end), c = fmax(lo, u_end);
    const double um = fmin(fmax(1.0 / 3.0, a), c); /* the least f on [a, c] */
    return graded(&l, um, a) + graded(&l, um, c);
}

/* The roots of f in (0, 1/2) for b > sqrt 27 (u2 < 1/3 < u3), by bisection on the brackets
 * that f's extrema give (f(0) = f(1/2) = 1/b^2 > 0, f(1/3) = 1/b^2 - 1/27 < 0); 0 and 0 if
 * there are none. */
static void roots_f(double b, double *u2, double *u3)
{
    *u2 = *u3 = 0.0;
    if (!(f_orbit(b, 1.0 / 3.0) < 0.0))
        return;
    for (int j = 0; j < 2; j++) {
        double lo = j == 0 ? 0.0 : 1.0 / 3.0, hi = j == 0 ? 1.0 / 3.0 : 0.5;
        for (int it = 0; it < 200; it++) {
            const double m = 0.5 * (lo + hi);
            if ((f_orbit(b, m) > 0.0) == (j == 0))
                lo = m;
            else
                hi = m;
        }
        *(j == 0 ? u2 : u3) = 0.5 * (lo + hi);
    }
}

/* The first root of f from u going in direction dir (+1 up, -1 down), or 0 if none before
 * u = 1/2 or u = 0. */
static double next_root(double b, double u, int dir)
{
    double u2, u3;
    roots_f(b, &u2, &u3);
    if (u2 == 0.0)
        return 0.0;
    if (u < 1.0 / 3.0) /* scattering region u <= u2 */
        return dir > 0 ? u2 : 0.0;
    return dir < 0 ? u3 : 0.0; /* trapped region u >= u3 */
}

static double tortoise_u(double u)
{
    return 1.0 / u + 2.0 * log((1.0 - 2.0 * u) / (2.0 * u)); /* r + 2 ln(r/2 - 1) */
}

/* t_emit of a disk hit from the ray's start, its direction there and at the hit. */
static double time_over_u(const umb_ray *ray, const umb_trace_result *res)
{
    const double b = ray->b, u0 = ray->u0, uh = 1.0 / res->r_hit;
    const int s0 = ray->w0 > 0.0 ? 1 : ray->w0 < 0.0 ? -1 : (u0 > 1.0 / 3.0 ? 1 : -1);
    const int sh = res->outgoing_at_hit ? -1 : 1;
    /* t_b = sum over legs of [int |dT| - s (r_*(end) - r_*(start))], r_*(inf) dropped */
    double t = u0 > 0.0 ? s0 * tortoise_u(u0) : 0.0;
    if (s0 == sh) {
        /* one leg: mapped around the nearer of a root ahead of the hit and one behind the
         * start (|dT| does not depend on the direction the leg is walked in) */
        const double ua = next_root(b, uh, s0), ub = u0 > 0.0 ? next_root(b, u0, -s0) : 0.0;
        const double da = ua != 0.0 ? fabs(ua - uh) : INFINITY;
        const double db = ub != 0.0 ? fabs(ub - u0) : INFINITY;
        t += (da <= db ? leg_quadrature(b, u0, ua, uh) : leg_quadrature(b, uh, ub, u0)) -
             s0 * tortoise_u(uh);
    } else {
        const double ut = next_root(b, fmax(u0, 1e-300), s0);
        t += leg_quadrature(b, u0, ut, ut) - 2.0 * s0 * tortoise_u(ut);
        t += leg_quadrature(b, uh, ut, ut) + s0 * tortoise_u(uh);
    }
    return -t;
}

/* The emission time along the exact orbit against the quadrature over u above, and against
 * rk4 at step 5e-4 (the Binet driver's Simpson rule on dG/dphi = b/(1 +- b w) is then good to
 * ~1e-11 relative; its dopri5 steps are too long for Simpson to give better than ~1e-6 M even
 * at 1e-13), on seeded disk hits of every kind of start, disks out to r = 1060. */
static void test_time(void)
{
    const int n = 1500;
    int compared = 0, legs2 = 0, with_rk4 = 0;
    double worst = 0.0, worst_rk4 = 0.0;
    for (int i = 0; i < n; i++) {
        umb_ray ray;
        const int kind = i % 3;
        if (kind == 0)
            ray = random_ray(0.0, 0.0, 0.5 + 30.0 * urand());
        else if (kind == 1) /* r log-uniform in [2.01, 1e3] */
            ray = random_ray(exp(log(2.01) + urand() * (log(1e3) - log(2.01))), 2 * urand() - 1, 0);
        else /* near and inside the photon sphere */
            ray = random_ray(2.01 + 1.5 * urand(), 2 * urand() - 1, 0);
        const int far = i % 2;
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 1, 2.0 + 4.0 * urand(),
                                far ? 60.0 + 1000.0 * urand() : 20.0 + 40.0 * urand());
        umb_trace_result a, a0, d;
        umb_trace(&ray, &o, &a0);
        if (a0.hit != UMB_HIT_DISK)
            continue;
        o.need_time = 1;
        umb_trace(&ray, &o, &a);
        /* the time changes nothing else */
        CHECK(a.hit == a0.hit && a.r_hit == a0.r_hit && a.order == a0.order &&
              a.steps == a0.steps);
        CHECK(!a0.time_valid && a.time_valid);
        compared++;
        legs2 += (ray.w0 > 0.0) == a.outgoing_at_hit;
        const double tq = time_over_u(&ray, &a);
        CHECK_NEAR(a.t_emit, tq, 1e-9 * (1.0 + fabs(tq)));
        worst = fmax(worst, fabs(a.t_emit - tq) / (1.0 + fabs(tq)));
        o.method = UMB_INTEGRATOR_RK4;
        o.step = 5e-4;
        umb_trace(&ray, &o, &d);
        if (d.hit != UMB_HIT_DISK || d.order != a.order || !d.time_valid)
            continue; /* rk4 at another crossing: near the shadow edge or a disk edge */
        with_rk4++;
        CHECK_NEAR(a.t_emit, d.t_emit, 1e-9 * (1.0 + fabs(d.t_emit)));
        worst_rk4 = fmax(worst_rk4, fabs(a.t_emit - d.t_emit) / (1.0 + fabs(d.t_emit)));
    }
    CHECK(compared > 400 && legs2 > 100 && with_rk4 > 400);
    printf("time: %d disk hits (%d past a turning point), worst |dt|/(1 + |t|) %.2g against "
           "the quadrature over u, %.2g against rk4 (%d hits)\n", compared, legs2, worst,
           worst_rk4, with_rk4);
}

/* The static observer at (r, theta) of the Kerr tests (kerr.h's ZAMO at a = 0; r = 0: the
 * distant camera, with screen coordinates n[0] = alpha, n[1] = beta) as an orbit-plane ray. */
static umb_ray schw_camera(double r, double th, const double n[3])
{
    const double er[3] = {sin(th), 0.0, cos(th)}, eth[3] = {cos(th), 0.0, -sin(th)};
    const double eph[3] = {0.0, 1.0, 0.0};
    umb_ray ray;
    ray.radial = 0;
    if (r == 0.0) { /* as test_kerr_exact.c's schw_from_screen */
        const double b = hypot(n[0], n[1]);
        for (int i = 0; i < 3; i++)
            ray.ex[i] = er[i], ray.ey[i] = (n[0] * eph[i] - n[1] * eth[i]) / b;
        ray.u0 = 0.0, ray.w0 = 1.0 / b, ray.b = b;
        return ray;
    }
    const double st = hypot(n[1], n[2]), lapse = sqrt(1.0 - 2.0 / r);
    for (int i = 0; i < 3; i++)
        ray.ex[i] = er[i], ray.ey[i] = (n[1] * eth[i] + n[2] * eph[i]) / st;
    ray.u0 = 1.0 / r;
    ray.b = r * st / lapse;
    ray.w0 = -ray.u0 * lapse * n[0] / st;
    return ray;
}

/* The emission time on a broad sample against the quadrature over u: pinhole cameras from
 * just outside the horizon (inside the photon sphere) to 1e5 M and the distant camera, b
 * grazing the critical value from both sides (to 1e-12 relative), disks that take orders 0-3;
 * and the Kerr closed form at a = 1e-9 (umb_kx_trace) on the same rays, which must join it
 * continuously. */
static void test_time_broad(void)
{
    static const double radii[] = {0.0, 2.0005, 2.02, 2.3, 2.7, 2.95, 2.999, 3.001, 3.5, 6.0, 30.0, 1e3, 1e5};
    static const double disks[][2] = {{2.0, 1e4}, {2.0, 3.3}, {3.3, 5.0}, {6.0, 20.0}};
    const int nr = (int)(sizeof radii / sizeof radii[0]);
    int compared = 0, orders[4] = {0, 0, 0, 0}, grazing = 0, inside = 0, with_kerr = 0;
    double worst = 0.0, worst_kerr = 0.0;
    for (int i = 0; i < 6000; i++) {
        const double r = radii[i % nr], th = (2.0 + 176.0 * urand()) * UMB_PI / 180.0;
        double n[3];
        const int graze = (i / nr) % 3 == 0;
        const double bc = UMB_SCHW_B_CRIT;
        /* grazing: b = b_c (1 +- 10^-k), k in [2, 12] */
        const double bg = bc * (1.0 + (urand() < 0.5 ? -1.0 : 1.0) * pow(10.0, -2.0 - 10.0 * urand()));
        if (r == 0.0) {
            const double b = graze ? bg : 12.0 * urand(), ang = 2.0 * UMB_PI * urand();
            n[0] = b * cos(ang), n[1] = b * sin(ang), n[2] = 0.0;
        } else {
            double sp = 2.0 * urand() - 1.0; /* sin of the angle from the radial */
            if (graze)
                sp = fmin(1.0, bg * sqrt(1.0 - 2.0 / r) / r);
            const double cp = (urand() < 0.5 ? -1.0 : 1.0) * sqrt(fmax(0.0, 1.0 - sp * sp));
            const double ang = 2.0 * UMB_PI * urand();
            n[0] = cp, n[1] = sp * cos(ang), n[2] = sp * sin(ang);
        }
        const umb_ray ray = schw_camera(r, th, n);
        const double *dk = disks[(i / 7) % 4];
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 1, dk[0], dk[1]);
        o.need_time = 1;
        umb_trace_result a;
        umb_trace(&ray, &o, &a);
        if (a.hit != UMB_HIT_DISK)
            continue;
        CHECK(a.time_valid && isfinite(a.t_emit));
        const double tq = time_over_u(&ray, &a);
        const double err = fabs(a.t_emit - tq) / fmax(1.0, fabs(tq));
        if (!(err <= 1e-9))
            fprintf(stderr, "time: r0 %.17g b %.17g w0 %.17g order %d r_hit %.17g: t %.17g, "
                    "quadrature %.17g\n", r, ray.b, ray.w0, a.order, a.r_hit, a.t_emit, tq);
        CHECK(err <= 1e-9);
        worst = fmax(worst, err);
        compared++;
        orders[a.order < 3 ? a.order : 3]++;
        grazing += fabs(ray.b / bc - 1.0) < 1e-6;
        inside += r > 0.0 && r < 3.0;
        /* the Kerr closed form at small spin: the difference must be linear in a (the
         * response at a = 1e-9 that at 1e-6, to 1% plus the 1e-9 floor of the comparison),
         * with no jump at a -> 0; checked where a = 1e-6 is still in the linear regime (it
         * moves t by less than 1e-4 relative: near the critical curve the winding amplifies
         * the spin's effect, by ~1e8 at 1e-9 of it), away from a start at a turning point */
        double dt[2];
        int ok = 1;
        for (int e = 0; e < 2 && ok; e++) {
            const double as = e == 0 ? 1e-6 : 1e-9;
            umb_kerr_ray kr;
            const int rc = r == 0.0 ? umb_kerr_ray_distant(as, th, n[0], n[1], &kr)
                                    : umb_kerr_ray_zamo(as, r, th, n, &kr);
            umb_trace_result k;
            ok = rc == 0 && umb_kx_trace(&kr, &o, &k, NULL) == 0 && k.hit == UMB_HIT_DISK &&
                 k.order == a.order && k.time_valid;
            dt[e] = ok ? k.t_emit - a.t_emit : 0.0;
        }
        if (!ok || !(fabs(dt[0]) < 1e-4 * fmax(1.0, fabs(a.t_emit))) || ray.w0 == 0.0)
            continue; /* (a camera at a turning point: t has a square-root branch in a) */
        with_kerr++;
        const double ek = fabs(dt[1] - 1e-3 * dt[0]) / fmax(1.0, fabs(a.t_emit));
        worst_kerr = fmax(worst_kerr, ek);
        if (!(ek <= 1e-9 + 0.01e-3 * fabs(dt[0])))
            fprintf(stderr, "kerr: r0 %.17g b %.17g order %d: t %.17g, shift at a = 1e-6 %.3g, at 1e-9 %.3g\n", r, ray.b, a.order, a.t_emit, dt[0], dt[1]);
        CHECK(ek <= 1e-9 + 0.01e-3 * fabs(dt[0]));
    }
    CHECK(compared > 1000 && grazing > 300 && inside > 300 && with_kerr > 0.8 * compared);
    CHECK(orders[0] > 100 && orders[1] > 50 && orders[2] > 10 && orders[3] > 10);
    printf("time, broad: %d disk hits (orders 0-3+: %d %d %d %d; %d grazing b to 1e-6, %d from "
           "inside the photon sphere), worst |dt|/max(1, |t|) %.2g against the quadrature; "
           "the Kerr closed form at a = 1e-9 off its linear response by %.2g (%d hits)\n",
           compared, orders[0], orders[1], orders[2], orders[3], grazing, inside, worst,
           worst_kerr, with_kerr);
}

/* Two rays within 1e-11 of the critical b against 50-digit quadrature (mpmath 1.3, tanh-sinh of
 * dt/du with the turning point removed by u = u2 - (u2 - u0) s^2; b, u0 the binary doubles
 * here): near the critical curve r4 - r3 and 1 - n sn^2 cancel to ~1e-6, and without care the
 * time at a hit far out on the escape leg was 1e-8 off. The crossing is put at the reference's
 * angle phi_hit by the orbit plane (z = sin(phi - phi1)). */
static void test_time_near_critical(void)
{
    static const struct {
        double u0, b, w0, phi_hit, r_hit, t;
    } ref[] = {
        /* from r = 3.5 inward, past the periapsis, the 9th crossing on the way out */
        {0.2857142857142857, 5.1961524227232756, 0.045294749102682774, 26.82647653781871,
         495.0325331077575, -638.30222437890292690},
        /* from infinity, the first crossing on the way in */
        {0.0, 5.1961524227133031, 0.19245008972962818, 1.41625811904649, 4.5724249652584286,
         0.96336954332863354305},
    };
    for (int i = 0; i < 2; i++) {
        const double p1 = fmod(ref[i].phi_hit, UMB_PI);
        const double ex[3] = {cos(p1), 0.0, -sin(p1)}, ey[3] = {sin(p1), 0.0, cos(p1)};
        umb_ray ray = ray_at(ref[i].u0, ref[i].b, 1, ex, ey);
        ray.w0 = ref[i].w0;
        umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 1, ref[i].r_hit * (1.0 - 1e-9),
                                ref[i].r_hit * (1.0 + 1e-9));
        o.need_time = 1;
        umb_trace_result a;
        umb_trace(&ray, &o, &a);
        CHECK(a.hit == UMB_HIT_DISK && a.time_valid);
        CHECK_NEAR(a.phi_end, ref[i].phi_hit, 1e-12);
        CHECK_NEAR(a.t_emit, ref[i].t, 1e-11 * fmax(1.0, fabs(ref[i].t)));
        printf("time near the critical b: t %.17g against %.17g\n", a.t_emit, ref[i].t);
    }
    /* A plunging ray from a camera 1e-9 M above the horizon, outward, against the same
     * quadrature: one ulp of u0 moves t by ~4e-7 M there (dt/dr0 ~ 2/(r0 - 2)), so 1e-6 M; the
     * horizon term's log, taken as ln|1 - n sn^2| with |nu| ~ 2e3, was 2.6e-3 M off */
    const double p1 = 0.6, ex[3] = {cos(p1), 0.0, -sin(p1)}, ey[3] = {sin(p1), 0.0, cos(p1)};
    umb_ray ray = ray_at(1.0 / (2.0 + 1e-9), 2.1731090786896687, -1, ex, ey);
    umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 1, 2.0, 1e4);
    o.need_time = 1;
    umb_trace_result a;
    umb_trace(&ray, &o, &a);
    CHECK(a.hit == UMB_HIT_DISK && a.time_valid && a.order == 0);
    CHECK_NEAR(a.r_hit, 4.1058367845173755, 1e-12);
    CHECK_NEAR(a.t_emit, -45.717896854576454, 1e-6);
    printf("time from 1e-9 M above the horizon: t %.17g against %.17g\n", a.t_emit,
           -45.717896854576454);
}

static void test_semantics(void)
{
    /* Radial rays (handled by geodesic.c; also by the analytic entry point itself). */
    umb_ray r = ray_at(0.1, 5.0, 1, EX, EY);
    r.radial = 1, r.b = 0.0, r.w0 = 1.0;
    umb_trace_opts o = opts(UMB_INTEGRATOR_ANALYTIC, 0, 0, 0);
    umb_trace_result res;
    umb_trace_analytic(&r, &o, &res);
    CHECK(res.hit == UMB_HIT_HORIZON && res.rmin == 2.0);
    r.w0 = -1.0;
    umb_trace_analytic(&r, &o, &res);
    CHECK(res.hit == UMB_HIT_SKY && res.dir_valid && res.dir[0] == 1.0 && res.rmin == 10.0);

    /* need_escape = 0 still gives the exact direction and the final crossing count. */
    r = ray_at(0.0, 5.2, 1, FX, FY);
    o.need_escape = 0;
    umb_trace(&r, &o, &res);
    CHECK(res.hit == UMB_HIT_SKY && res.dir_valid);
    CHECK(res.order == (int)floor((res.phi_end - 0.5 * UMB_PI) / UMB_PI) + 1);

    /* The disk behind the hole (the far side's higher order image): a ray with b = 6 face-on
     * passes its first crossing above r_out... set r_out small so only the 2nd crossing can
     * hit: order 1, outgoing, rmin = periapsis. */
    r = ray_at(0.0, 5.3, 1, FX, FY);
    o = opts(UMB_INTEGRATOR_ANALYTIC, 1, 2.0, 3.2);
    umb_trace(&r, &o, &res);
    umb_trace_opts on = o;
    on.method = UMB_INTEGRATOR_DOPRI5;
    umb_trace_result num;
    umb_trace(&r, &on, &num);
    CHECK(res.hit == num.hit && res.order == num.order);
    CHECK(res.outgoing_at_hit == num.outgoing_at_hit);
    CHECK_NEAR(res.r_hit, num.r_hit, 1e-9);
    CHECK_NEAR(res.rmin, num.rmin, 1e-9);

    /* The step cap applies to special-function evaluations. */
    o = opts(UMB_INTEGRATOR_ANALYTIC, 1, 2.0, 3.5);
    o.max_steps = 2;
    r = ray_at(0.0, 5.3, 1, FX, FY);
    umb_trace(&r, &o, &res);
    CHECK(res.hit == UMB_HIT_UNRESOLVED);

    /* Start exactly on the periapsis (w0 = 0): it moves outward, rmin is the start. */
    const double b = 7.0, rp = umb_schw_periapsis(b);
    r = ray_at(1.0 / rp, b, 1, EX, EY);
    r.w0 = 0.0;
    o = opts(UMB_INTEGRATOR_ANALYTIC, 0, 0, 0);
    umb_trace(&r, &o, &res);
    on = o;
    on.method = UMB_INTEGRATOR_DOPRI5;
    umb_trace(&r, &on, &num);
    CHECK(res.hit == UMB_HIT_SKY && num.hit == UMB_HIT_SKY);
    CHECK_NEAR(res.phi_end, num.phi_end, 1e-9);
    CHECK_NEAR(res.rmin, rp, 1e-12);
}

int main(void)
{
    test_special_functions();
    test_reference_deflections();
    test_near_critical();
    test_inside_photon_sphere();
    test_disk_radius();
    test_random_against_dopri5();
    test_time();
    test_time_broad();
    test_time_near_critical();
    test_semantics();
    CHECK_DONE();
}
