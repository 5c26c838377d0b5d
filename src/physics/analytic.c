/*
 * analytic.c - closed-form Schwarzschild photon orbits (see analytic.h).
 *
 * The orbit. With u = 1/r and phi the angle swept in the orbit plane, the first integral of
 * u'' + u = 3u^2 is
 *     u'^2 = f(u) = 2u^3 - u^2 + 1/b^2          (Chandrasekhar 1983, eq. 20.8 and 20.10),
 * so phi = int du / sqrt(f(u)) between two radii is an elliptic integral of the first kind,
 * and u(phi) an elliptic function: u = 1/6 + 2 P(phi - phi0; 1/12, 1/216 - 1/(4 b^2))
 * (Hagihara 1931; Gibbons and Vyska 2012). f has a local maximum 1/b^2 at u = 0 and a local
 * minimum 1/b^2 - 1/27 at u = 1/3, which gives three cases, with delta = b^2 - 27:
 *
 *   delta > 0: three real roots u1 < 0 < u2 < 1/3 < u3 < 1/2, f = 2 (u-u1)(u-u2)(u-u3).
 *     SCATTER (0 <= u <= u2, camera outside the photon sphere): Byrd and Friedman 233.00,
 *        sn^2(w, k) = (u - u1)/(u2 - u1),  k^2 = (u2 - u1)/(u3 - u1),  w = sqrt((u3-u1)/2) phi;
 *        periapsis u2 at w = K, escape (u = 0) on the way back out.
 *     TRAPPED (u >= u3, inside the photon sphere): Byrd and Friedman 236.00, same k and scale,
 *        sn^2(w, k) = (u - u3)/(u - u2); apoapsis u3 at w = 0, capture at u = 1/2.
 *   delta < 0: one real root u1 < 0 and a pair m +- i n, f = 2 (u-u1)((u-m)^2 + n^2).
 *     PLUNGE: Byrd and Friedman 239.00, with A^2 = (m - u1)^2 + n^2,
 *        cn(w, k) = (A - (u - u1))/(A + (u - u1)),  k^2 = (A + m - u1)/(2A),  w = sqrt(2A) phi;
 *        every ray ends: captured going in, escaped going out.
 *   delta = 0 cannot happen: b*b = 27 has no solution in binary floating point, so delta is
 *     computed as fma(b, b, -27), exact to one rounding and never zero.
 *
 * In each case the phase w is linear in phi along the whole ray (through turning points, where
 * sn^2 is even about w = K or w = 0), so the ray is w(phi) = W(u0) + sgn s phi with W the
 * inverse map. W is the Legendre integral F(am, k) = sin(am) R_F(cos^2 am, 1 - k^2 sin^2 am, 1)
 * (DLMF 19.25.5) and the complete K = R_F(0, 1 - k^2, 1) (DLMF 19.25.1); the angle to an end
 * or turning point is a difference of phases, and u at an equatorial crossing is one Jacobi
 * function evaluation. A ray costs three R_F (K, its start, its end) plus one Jacobi call per
 * equatorial crossing that could be a disk hit.
 *
 * b -> sqrt(27) without loss. The roots come from the trigonometric form of the cubic,
 * u_j = 1/6 + cos((theta - 2 pi j)/3)/3 with cos(theta) = 1 - 54/b^2, but every quantity is
 * taken from an angle computed by atan2 (theta = 2 atan2(sqrt 27, sqrt delta) and its
 * supplement psi = pi - theta = 2 atan2(sqrt delta, sqrt 27)) and the root differences from
 * product formulas (u3 - u2 = sin(psi/3)/sqrt 3, ...), so 1 - k^2 = (u3 - u2)/(u3 - u1) keeps
 * full relative precision as it goes to zero, and with it K ~ ln(4/k'), the winding angle. The
 * one-real-root case uses Cardano's formula written around the double root (cube root as
 * expm1(log1p(eps)/3)) for the same reason. Jacobi functions near the quarter period are taken
 * through cn(K - t) = k' sn t / dn t (A&S 16.8.1), which keeps the relative precision of the
 * radius of a crossing near the photon sphere.
 *
 * Semantics match the numerical driver in geodesic.c: the same first crossing angle, a crossing
 * counted if it comes before the end (capture at u = 1/2 or escape at u = 0), a disk hit at the
 * first crossing with r_in <= r <= r_out, outgoing_at_hit when dr/dphi > 0 there, rmin from the
 * periapsis when it was passed.
 */
#include "physics/analytic.h"

#include <math.h>

#include "physics/constants.h"
#include "physics/elliptic.h"
#include "physics/kerr_exact.h"
#include "physics/schwarzschild.h"

#define SQRT3 1.7320508075688772935
#define SQRT27 5.1961524227066318806 /* = 3 sqrt 3 */

/* ---------------------------------------------------------------------------------------- */
/* The orbit of one impact parameter                                                         */

typedef enum { ORB_SCATTER, ORB_TRAPPED, ORB_PLUNGE } orb_kind;

typedef struct {
    orb_kind kind;
    double m, m1;             /* Jacobi parameter k^2 and 1 - k^2 */
    double s;                 /* dw/dphi */
    double kk;                /* K(m) */
    double u1, u2, u3;        /* three real roots (SCATTER, TRAPPED); u1 alone for PLUNGE */
    double d21, d31, d32;     /* u2 - u1, u3 - u1, u3 - u2 */
    double half_minus_u3;     /* 1/2 - u3, without cancellation */
    double aj;                /* PLUNGE: A = |u1 - (m + i n)| */
    double pm, pn;            /* PLUNGE: the pair m +- i n */
    long evals;
} orbit;

/* Roots and modulus for delta = b^2 - 27 > 0 (three real roots). */
static void setup_real_roots(orbit *o, double delta)
{
    const double sd = sqrt(delta);
    const double theta = 2.0 * atan2(SQRT27, sd); /* cos(theta) = 1 - 54/b^2, theta in (0, pi) */
    const double psi = 2.0 * atan2(sd, SQRT27);   /* pi - theta, accurate as b -> sqrt 27 */
    o->u3 = 1.0 / 6.0 + cos(theta / 3.0) / 3.0;
    /* Differences of cos((theta - 2 pi j)/3)/3 by the sum-to-product formulas. */
    o->d21 = sin(theta / 3.0) / SQRT3;
    o->d32 = sin(psi / 3.0) / SQRT3;
    o->d31 = sin((UMB_PI + psi) / 3.0) / SQRT3;
    /* u1 + u2 = 1/2 - u3 = (1 - cos(theta/3))/3 (the roots sum to 1/2, Vieta). */
    const double st6 = sin(theta / 6.0);
    o->half_minus_u3 = 2.0 / 3.0 * st6 * st6;
    o->u2 = 0.5 * (o->half_minus_u3 + o->d21);
    o->u1 = 0.5 * (o->half_minus_u3 - o->d21);
    o->m = o->d21 / o->d31;
    o->m1 = o->d32 / o->d31;
    o->s = sqrt(0.5 * o->d31);
}

/* Roots and modulus for delta < 0 (one real root, complex pair). */
static void setup_complex_roots(orbit *o, double b, double delta)
{
    /* Cardano for v = u - 1/6: v^3 - v/12 + q = 0, q = 1/(2 b^2) - 1/108. Its real root is
     * -(A + B) with (6A)^3 = 1 + eps, eps = 2 (|delta| + sqrt(27 |delta|)) / b^2, and
     * A B = 1/36; the complex pair is (A + B)/2 +- i (sqrt 3/2)(A - B), shifted by 1/6. */
    const double ad = -delta;
    const double eps = 2.0 * (ad + SQRT27 * sqrt(ad)) / (b * b);
    const double tau = expm1(log1p(eps) / 3.0); /* 6A - 1, exact as eps -> 0 */
    const double t = 1.0 + tau;                 /* 6A; 6B = 1/t */
    o->u1 = (1.0 - t - 1.0 / t) / 6.0;
    const double n = SQRT3 / 12.0 * tau * (2.0 + tau) / t; /* (sqrt3/2)(A - B) */
    const double mu = 0.25 - 1.5 * o->u1;                   /* Re(pair) - u1 = 1/4 - 3 u1/2 */
    o->aj = hypot(mu, n);
    o->pm = o->u1 + mu, o->pn = n;
    o->m = (o->aj + mu) / (2.0 * o->aj);
    o->m1 = n * n / (2.0 * o->aj * (o->aj + mu)); /* (A - mu)/(2A) without cancellation */
    o->s = sqrt(2.0 * o->aj);
}

static double rf(orbit *o, double x, double y, double z)
{
    o->evals++;
    return umb_carlson_rf(x, y, z);
}

/* Phase w of radius u on the orbit (the inverse of u(w)). */
static double phase(orbit *o, double u)
{
    switch (o->kind) {
    case ORB_SCATTER: {
        /* sin^2 am = (u - u1)/d21, cos^2 am = (u2 - u)/d21, 1 - k^2 sin^2 am = (u3 - u)/d31 */
        const double a = fmax(u - o->u1, 0.0), c = fmax(o->u2 - u, 0.0);
        return sqrt(a / o->d21) * rf(o, c / o->d21, (o->u3 - u) / o->d31, 1.0);
    }
    case ORB_TRAPPED: {
        /* sin^2 am = (u - u3)/(u - u2); R_F being homogeneous of degree -1/2 (DLMF 19.16.1),
         * w = sqrt(u - u3) R_F(d32, (u - u1) d32/d31, u - u2). */
        const double a = u >= 0.5 ? o->half_minus_u3 : fmax(u - o->u3, 0.0);
        return sqrt(a) * rf(o, o->d32, (u - o->u1) * o->d32 / o->d31, u - o->u2);
    }
    default: {
        /* cos am = (A - x)/(A + x), x = u - u1; am > pi/2 beyond x = A: F = 2K - F(pi - am). */
        const double x = u - o->u1, den = o->aj + x;
        const double c = (o->aj - x) / den, sn = 2.0 * sqrt(o->aj * x) / den;
        const double f = sn * rf(o, c * c, c * c + o->m1 * sn * sn, 1.0);
        return c >= 0.0 ? f : 2.0 * o->kk - f;
    }
    }
}

/* Radius u at phase w, and du/dw. */
static double radius_at(orbit *o, double w, double *dudw)
{
    double sn, cn, dn;
    o->evals++;
    umb_jacobi(w, o->m, o->m1, o->kk, &sn, &cn, &dn);
    switch (o->kind) {
    case ORB_SCATTER:
        *dudw = 2.0 * o->d21 * sn * cn * dn;
        /* whichever of sn^2, cn^2 is small carries the precision */
        return sn * sn <= 0.5 ? o->u1 + o->d21 * sn * sn : o->u2 - o->d21 * cn * cn;
    case ORB_TRAPPED:
        *dudw = 2.0 * o->d32 * sn * dn / (cn * cn * cn);
        return o->u2 + o->d32 / (cn * cn);
    default:
        *dudw = 2.0 * o->aj * sn * dn / ((1.0 + cn) * (1.0 + cn));
        return o->u1 + o->aj * (1.0 - cn) / (1.0 + cn);
    }
}

void umb_trace_analytic(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res)
{
    umb_trace_result_reset(res, ray->u0);
    const double r0 = res->rmin;
    const double b = ray->b, u0in = ray->u0;
    if (ray->radial || !(b > 1e-100)) { /* b below 1e-100 is radial to double precision */
        /* As geodesic.c: inward goes straight in, outward straight out along ex. */
        if (ray->w0 > 0.0) {
            res->hit = UMB_HIT_HORIZON;
            res->rmin = UMB_SCHW_HORIZON;
        } else {
            res->hit = UMB_HIT_SKY;
            for (int i = 0; i < 3; i++)
                res->dir[i] = ray->ex[i];
            res->dir_valid = 1;
        }
        return;
    }
    if (!(u0in >= 0.0) || !isfinite(b))
        return; /* not a ray: unresolved */
    if (b > 1e100) {
        /* b^2 would overflow: the orbit is the straight line u = u0 cos phi + w0 sin phi
         * (u'' + u = 0; the 3u^2 term is below 1e-100 of it), which never comes near a disk. */
        const double alpha = atan2(u0in, ray->w0);
        res->hit = UMB_HIT_SKY;
        res->phi_end = UMB_PI - alpha;
        const double phi1 = umb_ray_first_crossing(ray);
        if (phi1 > 0.0 && phi1 < res->phi_end)
            res->order = (int)ceil((res->phi_end - phi1) / UMB_PI);
        umb_ray_point(ray, res->phi_end, res->dir);
        res->dir_valid = 1;
        if (ray->w0 > 0.0)
            res->rmin = fmin(r0, 1.0 / hypot(u0in, ray->w0));
        return;
    }
    if (u0in >= 0.5) { /* at or inside the horizon */
        res->hit = UMB_HIT_HORIZON;
        res->rmin = UMB_SCHW_HORIZON;
        return;
    }

    /* Direction of travel in u: the sign of w0, or at a turning point the sign of
     * u'' = u (3u - 1) (outward below the photon sphere's u, inward above it). */
    const int sgn = ray->w0 > 0.0 ? 1 : ray->w0 < 0.0 ? -1 : (u0in > 1.0 / 3.0 ? 1 : -1);
    const double delta = fma(b, b, -27.0);

    orbit o;
    o.evals = 0;
    o.aj = 0.0;
    if (delta > 0.0) {
        setup_real_roots(&o, delta);
        o.kind = u0in < 1.0 / 3.0 ? ORB_SCATTER : ORB_TRAPPED;
    } else {
        setup_complex_roots(&o, b, delta);
        o.kind = ORB_PLUNGE;
    }
    o.kk = rf(&o, 0.0, o.m1, 1.0);

    /* The start, clamped into the allowed region (f(u0) = w0^2 >= 0 holds up to rounding). */
    double u0 = u0in;
    if (o.kind == ORB_SCATTER)
        u0 = fmin(u0, o.u2);
    else if (o.kind == ORB_TRAPPED)
        u0 = fmax(u0, o.u3);
    const double w_start = phase(&o, u0);

    /* The end and the turning point, as phases measured along the ray. */
    double phi_end, phi_turn = -1.0;
    umb_hit end;
    int escapes;
    if (o.kind == ORB_SCATTER) {
        const double wz = phase(&o, 0.0);
        end = UMB_HIT_SKY;
        if (sgn > 0) {
            phi_turn = (o.kk - w_start) / o.s; /* periapsis */
            phi_end = (2.0 * o.kk - w_start - wz) / o.s;
        } else {
            phi_end = (w_start - wz) / o.s;
        }
    } else if (o.kind == ORB_TRAPPED) {
        const double wh = phase(&o, 0.5);
        end = UMB_HIT_HORIZON;
        if (sgn > 0) {
            phi_end = (wh - w_start) / o.s;
        } else {
            phi_turn = w_start / o.s; /* apoapsis */
            phi_end = (w_start + wh) / o.s;
        }
    } else {
        end = sgn > 0 ? UMB_HIT_HORIZON : UMB_HIT_SKY;
        const double we = phase(&o, sgn > 0 ? 0.5 : 0.0);
        phi_end = sgn > 0 ? (we - w_start) / o.s : (w_start - we) / o.s;
    }
    phi_end = fmax(phi_end, 0.0);
    escapes = end == UMB_HIT_SKY;

    /* Outgoing (dr/dphi > 0, u decreasing) at angle phi. */
#define OUTGOING(phi)                                                                  \
    (o.kind == ORB_SCATTER   ? (sgn < 0 || (phi) > phi_turn)                           \
     : o.kind == ORB_TRAPPED ? (sgn < 0 && (phi) < phi_turn)                           \
                             : sgn < 0)

    /* Equatorial crossings phi1 + j pi before the end. A crossing needs its radius only while
     * it could be a disk hit: once a scattering or plunging ray is outgoing beyond r_out it
     * only moves out, so the rest are counted without evaluation. */
    const double phi1 = umb_ray_first_crossing(ray);
    const double u_out = opts->disk ? 1.0 / opts->r_out : 0.0;
    int evaluate = opts->disk;
    if (o.kind == ORB_SCATTER && o.u2 < u_out)
        evaluate = 0; /* the periapsis is beyond the disk */
    int hit_disk = 0;
    double phi_hit = 0.0, u_hit = 0.0, dudw_hit = 0.0;
    if (phi1 > 0.0) {
        for (long j = 0;; j++) {
            const double phk = phi1 + (double)j * UMB_PI;
            if (!(phk < phi_end))
                break;
            if (!evaluate) {
                /* the remaining crossings, counted at once */
                const double rest = ceil((phi_end - phk) / UMB_PI);
                res->order += (int)fmin(rest, 1e9);
                break;
            }
            if (o.evals >= opts->max_steps) {
                res->steps = o.evals;
                res->hit = UMB_HIT_UNRESOLVED;
                return;
            }
            double dudw;
            const double uk = radius_at(&o, w_start + sgn * o.s * phk, &dudw);
            const double rk = 1.0 / uk;
            if (rk >= opts->r_in && rk <= opts->r_out) {
                hit_disk = 1;
                phi_hit = phk, u_hit = uk, dudw_hit = dudw;
                break;
            }
            res->order++;
            if (o.kind != ORB_TRAPPED && OUTGOING(phk) && uk < u_out)
                evaluate = 0;
        }
    }
    res->steps = o.evals;
    if (o.evals > opts->max_steps) {
        res->hit = UMB_HIT_UNRESOLVED;
        return;
    }

    const double r_peri = 1.0 / o.u2; /* only used for SCATTER */
    if (hit_disk) {
        res->hit = UMB_HIT_DISK;
        res->r_hit = 1.0 / u_hit;
        res->phi_end = phi_hit;
        res->outgoing_at_hit = OUTGOING(phi_hit);
        double rmin = fmin(r0, res->r_hit);
        if (o.kind == ORB_SCATTER && sgn > 0 && phi_hit > phi_turn)
            rmin = fmin(rmin, r_peri);
        res->rmin = rmin;
        /* the first integral at the hit, u' from the Jacobi derivative */
        const double wphi = sgn * o.s * dudw_hit;
        res->drift = fabs(b * b * (wphi * wphi + u_hit * u_hit * (1.0 - 2.0 * u_hit)) - 1.0);
        if (opts->need_time) {
            /* The coordinate time of flight in closed form: kerr_exact.c's at a = 0, where t
             * is a purely radial integral in Mino time and the Mino time of the hit is phi / b
             * (kerr_exact.h, umb_kx_radial_init), on this orbit's roots: R(r) = r^4 b^2 f(1/r)
             * has the roots 0 and 1/u of those of f (lambda = b, eta = 0). */
            umb_kx_roots ro;
            ro.r1 = 1.0 / o.u1, ro.r2 = 0.0;
            if (o.kind == ORB_PLUNGE) { /* 1/(m +- i n) = (m -+ i n)/(m^2 + n^2) */
                const double q = o.pm * o.pm + o.pn * o.pn;
                ro.cls = UMB_KX_COMPLEX2, ro.r3 = o.pm / q, ro.r4 = o.pn / q, ro.r43 = 0.0;
            } else { /* r4 - r3 = (u3 - u2)/(u2 u3) */
                ro.cls = UMB_KX_TURN, ro.r3 = 1.0 / o.u3, ro.r4 = 1.0 / o.u2;
                ro.r43 = o.d32 / (o.u2 * o.u3);
            }
            umb_kx_orbit ko;
            if (umb_kx_radial_init(&ko, 0.0, b, 0.0, &ro, u0, sgn > 0 ? 1 : 0, UMB_KX_TIME) == 0) {
                const double t = umb_kx_radial_time(&ko, phi_hit / b);
                if (isfinite(t)) {
                    res->t_emit = t;
                    res->time_valid = 1;
                }
            }
            /* steps stays the orbit's count: as with every tracer, the time changes no result
             * but itself */
        }
        return;
    }
    res->hit = end;
    res->phi_end = phi_end;
    if (escapes) {
        umb_ray_point(ray, phi_end, res->dir);
        res->dir_valid = 1;
        res->rmin = (o.kind == ORB_SCATTER && sgn > 0) ? fmin(r0, r_peri) : r0;
    } else {
        res->rmin = UMB_SCHW_HORIZON;
    }
#undef OUTGOING
}
