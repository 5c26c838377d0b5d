/*
 * geodesic.c - the per-ray driver for the Binet-form integrators (dopri5, rk4); see geodesic.h.
 *
 * Events along a ray, in the order they are tested after each accepted step:
 *   u >= 1/2            captured by the horizon (r = 2);
 *   u <= 0              escaped: the root is refined by Newton on the step length, giving the
 *                       exact asymptotic direction (no "outer radius" bending is lost);
 *   phi = next crossing the step was shortened to land on the equatorial plane: a disk hit if
 *                       r_in <= r <= r_out, otherwise one more crossing counted;
 *   outgoing, u < 1/3   (only when the escape direction is not wanted) nothing more can happen:
 *                       past the photon sphere an outgoing ray has u'' = u(3u - 1) < 0, so it
 *                       never turns back, and beyond r_out it meets no more disk.
 */
#include "physics/geodesic.h"

#include <math.h>
#include <stddef.h>

#include "physics/analytic.h"
#include "physics/binet.h"
#include "physics/constants.h"
#include "physics/hermite.h"
#include "physics/schwarzschild.h"
#include "physics/slab_layer.h"

void umb_trace_seed(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res);

void umb_ray_point(const umb_ray *ray, double phi, double out[3])
{
    const double c = cos(phi), s = sin(phi);
    for (int i = 0; i < 3; i++)
        out[i] = c * ray->ex[i] + s * ray->ey[i];
}

/* One step of the chosen method without error control (used to refine the escape root). */
static umb_binet_state plain_step(umb_integrator m, umb_binet_state y, double h)
{
    umb_binet_state out;
    if (m == UMB_INTEGRATOR_RK4)
        return umb_rk4_step(y, h);
    (void)umb_binet_dopri5(y, h, 1.0, 1.0, &out);
    return out;
}

/* First angle phi > 0 at which the orbit plane meets z = 0, or -1 if the orbit lies in it.
 * z(phi) = ex_z cos phi + ey_z sin phi = R cos(phi - phi1): zeros at phi1 + pi/2 + k pi. */
double umb_ray_first_crossing(const umb_ray *ray)
{
    const double ez = ray->ex[2], yz = ray->ey[2];
    if (ez == 0.0 && yz == 0.0)
        return -1.0;
    double phi = fmod(atan2(yz, ez) + 0.5 * UMB_PI, UMB_PI);
    if (phi < 0.0)
        phi += UMB_PI;
    if (phi < 1e-12) /* the start point itself lies in the plane: not a crossing */
        phi += UMB_PI;
    return phi;
}

/* The azimuth of a disk hit at swept angle phi_end in the orbit plane. */
static void set_hit_azimuth(const umb_ray *ray, umb_trace_result *res)
{
    if (res->hit != UMB_HIT_DISK)
        return;
    double p[3];
    umb_ray_point(ray, res->phi_end, p);
    res->hit_azimuth = atan2(p[1], p[0]);
}

/* t_emit at radius r from the leg-regularised time (see the driver): the backward ray's
 * coordinate time is t = G + G_const - s r_*(r) with r_* = r + 2 ln(r/2 - 1) and s the leg's
 * direction; emitted t before it is received. */
static double emission_time(double G, double G_const, double s_leg, double r)
{
    const double rstar = r + 2.0 * log(fmax(r / 2.0 - 1.0, 1e-300));
    return -(G + G_const - s_leg * rstar);
}

static void trace_radial(const umb_ray *ray, umb_trace_result *res)
{
    const double r0 = ray->u0 > 0.0 ? 1.0 / ray->u0 : INFINITY;
    if (ray->w0 > 0.0) { /* inward: straight into the hole */
        res->hit = UMB_HIT_HORIZON;
        res->rmin = UMB_SCHW_HORIZON;
    } else {
        res->hit = UMB_HIT_SKY;
        res->rmin = r0;
        for (int i = 0; i < 3; i++)
            res->dir[i] = ray->ex[i];
        res->dir_valid = 1;
    }
}

/* A radial ray through the slab: position direction ex fixed, z = r ex_z, and for E = 1
 * |dr/dlambda| = 1 (a radial null geodesic), so the column over [ra, rb] is the Gaussian's
 * integral in r, erf in closed form. Reported in pieces of at most 5% in r (the gas's g and T
 * change along them) up to where |z| reaches the resolved height; the time is r_* apart from
 * the start (t + s r_* is constant along a radial null ray). */
static void trace_radial_layer(const umb_ray *ray, const umb_trace_opts *opts,
                               const umb_layer *layer, umb_trace_result *res)
{
    const double r0 = ray->u0 > 0.0 ? 1.0 / ray->u0 : INFINITY;
    const int inward = ray->w0 > 0.0;
    const double H = layer->thickness, X = umb_layer_extent(layer), ez = fabs(ray->ex[2]);
    const double zlim = ez > 0.0 ? X * H / ez : INFINITY; /* r beyond which |z| > X H */
    double lo = fmax(opts->r_in, UMB_SCHW_HORIZON), hi = fmin(opts->r_out, zlim);
    lo = inward ? lo : fmax(lo, r0);
    hi = inward ? fmin(hi, r0) : hi;
    const double rstar0 = isfinite(r0) ? r0 + 2.0 * log(r0 / 2.0 - 1.0) : 0.0;
    const double k = ez / (H * sqrt(2.0));
    for (double a = inward ? hi : lo; hi > lo;) {
        const double b = inward ? fmax(lo, a / 1.05) : fmin(hi, a * 1.05);
        const double ra = fmin(a, b), rb = fmax(a, b);
        const double col = ez > 0.0 ? sqrt(0.5 * UMB_PI) * H / ez * (erf(k * rb) - erf(k * ra))
                                    : rb - ra;
        umb_layer_segment seg;
        seg.r = 0.5 * (ra + rb);
        seg.z = ray->ex[2] * seg.r;
        seg.azimuth = atan2(ray->ex[1], ray->ex[0]);
        seg.outgoing = !inward;
        seg.column = col;
        seg.order = 0;
        seg.r_ends[0] = a;
        seg.r_ends[1] = b;
        for (int e = 0; e < 2; e++) { /* t_b = s (r_*(r_0) - r_*(r)), s = +1 inward */
            const double r = seg.r_ends[e], rs = r + 2.0 * log(r / 2.0 - 1.0);
            seg.t_ends[e] = -(inward ? rstar0 - rs : rs - rstar0);
        }
        seg.t_emit = 0.5 * (seg.t_ends[0] + seg.t_ends[1]);
        seg.time_valid = opts->need_time && (isfinite(r0) || inward);
        if (col > 0.0 && umb_slab_report(layer, &seg, res)) {
            res->rmin = fmin(r0, inward ? seg.r : r0);
            return;
        }
        if (b == (inward ? lo : hi))
            break;
        a = b;
    }
    trace_radial(ray, res);
}

void umb_trace_result_reset(umb_trace_result *res, double u0)
{
    res->hit = UMB_HIT_UNRESOLVED;
    res->order = 0;
    res->r_hit = 0.0;
    res->phi_end = 0.0;
    res->outgoing_at_hit = 0;
    res->dir[0] = res->dir[1] = res->dir[2] = 0.0;
    res->dir_valid = 0;
    res->steps = 0;
    res->drift = 0.0;
    res->hit_azimuth = 0.0;
    res->t_emit = 0.0;
    res->time_valid = 0;
    res->rmin = u0 > 0.0 ? 1.0 / u0 : INFINITY;
}

/* z / r on the unit sphere at swept angle phi, and its phi-derivative. */
static void zeta(const umb_ray *ray, double phi, double *z, double *dz)
{
    double c, s;
#if defined(__GNUC__) && !defined(__clang__)
    /* one sincos call: where only one of z, dz is read first, gcc otherwise sinks cos and sin
     * into separate calls (glibc's sincos returns the same values as sin and cos); clang has
     * no such builtin */
    __builtin_sincos(phi, &s, &c);
#else
    c = cos(phi), s = sin(phi);
#endif
    *z = c * ray->ex[2] + s * ray->ey[2];
    *dz = -s * ray->ex[2] + c * ray->ey[2];
}

/* The layer's integrand exp(-z^2/2H^2) dlambda/dphi at (phi, u): dlambda/dphi = r^2 / L =
 * 1 / (u^2 b) for E = 1; zero off the disk's radii. */
static double layer_density(const umb_ray *ray, const umb_trace_opts *opts, double H,
                            double phi, double u)
{
    if (!(u > 0.0))
        return 0.0;
    const double r = 1.0 / u;
    if (r < opts->r_in || r > opts->r_out)
        return 0.0;
    double zc, dzc;
    zeta(ray, phi, &zc, &dzc);
    return umb_slab_gauss(zc * r, H) / (u * u * ray->b);
}

/* The largest step in phi from (phi, y) near the slab (slab_layer.h): zc = zeta moves at most at
 * its amplitude R_z; no cap inward below the photon sphere inside r_in (certain capture) or
 * outward beyond r_out: no slab is met. */
static double layer_step_cap(const umb_ray *ray, const umb_trace_opts *opts,
                             const umb_layer *layer, double phi, umb_binet_state y)
{
    if (!(y.u > 0.0))
        return INFINITY;
    const double r = 1.0 / y.u;
    if ((r < opts->r_in && y.w > 0.0 && r < 3.0) || (r > opts->r_out && y.w < 0.0))
        return INFINITY;
    double zc, dzc;
    zeta(ray, phi, &zc, &dzc);
    const double rz = hypot(ray->ex[2], ray->ey[2]);
    return umb_slab_step_cap(layer, opts, r, zc, dzc, -y.w * r * r, rz);
}

/* Fraction of the step (y -> y1 over h) at which the ray meets a slab edge (slab_layer.h;
 * u' = w). */
static double layer_edge_fraction(const umb_ray *ray, const umb_trace_opts *opts,
                                  const umb_layer *layer, double phi, umb_binet_state y,
                                  umb_binet_state y1, double h)
{
    if (!(y.u > 0.0 && y1.u > 0.0))
        return 1.0;
    double z0, z1, dz;
    zeta(ray, phi, &z0, &dz);
    zeta(ray, phi + h, &z1, &dz);
    return umb_slab_edge_fraction(layer, opts, h, y.u, y.w, z0, y1.u, y1.w, z1,
                                  UMB_SLAB_EDGE_BITS_BINET);
}

void umb_trace(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res)
{
    umb_trace_layer(ray, opts, NULL, res);
}

void umb_trace_layer(const umb_ray *ray, const umb_trace_opts *opts, const umb_layer *layer,
                     umb_trace_result *res)
{
    umb_trace_result_reset(res, ray->u0);
    /* a soft disk has no plane to stop at; without a disk there is nothing to integrate */
    if (layer && !(opts->disk && layer->thickness > 0.0))
        layer = NULL;
    if (ray->radial) {
        if (layer)
            trace_radial_layer(ray, opts, layer, res);
        else
            trace_radial(ray, res);
        return;
    }
    if (opts->method == UMB_INTEGRATOR_SEED) {
        umb_trace_seed(ray, opts, res);
        return;
    }
    if (opts->method == UMB_INTEGRATOR_ANALYTIC) {
        umb_trace_analytic(ray, opts, res);
        set_hit_azimuth(ray, res);
        return;
    }

    const int dopri = opts->method == UMB_INTEGRATOR_DOPRI5;
    const double tol = opts->tolerance;
    /* Absolute and relative bound alike (Hairer's norm with atol = rtol). Scaling atol by 1/b
     * (u and w are ~1/b far out) was measured: 50% more steps for the default scene, no gain in
     * the disk-hit radius, so the plain bound stays. */
    const double atol = tol;
    const double u_out = opts->disk ? 1.0 / opts->r_out : 0.0;
    double phi_cross = umb_ray_first_crossing(ray);
    const int crossings = phi_cross > 0.0;
    double phi = 0.0;
    umb_binet_state y = {ray->u0, ray->w0};
    /* First dopri5 step: a small fraction of the scale on which u changes; it grows quickly. */
    double h = dopri ? fmin(0.1, 0.05 * fmax(y.u, 0.01) / fmax(fabs(y.w), 1e-300)) : opts->step;
    /* The cap keeps one step from leaping across the u < 0 excursion past an escape (about pi
     * wide) and across a disk edge at loose tolerances: at 1 rad, tolerances 1e-3 and 1e-4 put
     * rays on the wrong side of an edge or of the photon sphere (docs/validation.md). */
    const double h_max = dopri ? 0.5 : opts->step;
    int passed_periapsis = 0;
    double r_end = INFINITY;
    /* Coordinate time, regularised: G = t + s r_*(r) + const with the tortoise radius
     * r_* = r + 2 ln(r/2 - 1), s = +1 while the ray moves in (w > 0) and -1 while it moves out,
     * obeys dG/dphi = dt/dphi + s d(r_*)/dphi = (1/b - s w)/(u^2 f), which by the first integral
     * is b / (1 + s b w): finite at u = 0, so rays from infinity have a finite G, and bounded by
     * b on either leg (the in-leg form b / (1 + b w) kept on the way out would grow like r^2 and
     * amplify the state's error there, 2e-3 M at r ~ 100 at the default tolerance). s is held
     * for a step and flipped after the step in which w changed sign, at that step's end r_1,
     * which keeps t continuous by adding (s_new - s_old) r_*(r_1) to the constant; the constant
     * starts as s r_*(r_0), 0 for a start at infinity (a plane wavefront). */
    const int timed = opts->need_time;
    double G = 0.0;
    int G_ok = 1;
    double s_leg = ray->w0 > 0.0 ? 1.0 : ray->w0 < 0.0 ? -1.0 : (ray->u0 > 1.0 / 3.0 ? 1.0 : -1.0);
    double G_const = 0.0;
    if (timed && ray->u0 > 0.0) {
        const double r0 = 1.0 / ray->u0;
        G_const = s_leg * (r0 + 2.0 * log(r0 / 2.0 - 1.0));
    }

    for (;;) {
        if (res->steps >= opts->max_steps) {
            res->hit = UMB_HIT_UNRESOLVED;
            r_end = 1.0 / y.u;
            break;
        }
        double h_try = fmin(h, h_max);
        if (layer)
            h_try = fmin(h_try, layer_step_cap(ray, opts, layer, phi, y));
        int to_cross = 0;
        if (crossings && phi + h_try >= phi_cross) {
            h_try = phi_cross - phi;
            to_cross = 1;
        }
        umb_binet_state y1;
        double h_next = h;
        res->steps++;
        if (dopri) {
            const double err = umb_binet_dopri5(y, h_try, tol, atol, &y1);
            if (!umb_dopri5_accepted(err)) { /* reject: shrink, at most by 5x */
                h = h_try * umb_dopri5_factor(err);
                continue;
            }
            h_next = h_try * umb_dopri5_factor(err);
            if (to_cross) /* a shortened step says nothing about the step size the ray needs */
                h_next = fmax(h_next, h);
        } else {
            y1 = umb_rk4_step(y, h_try);
            h_next = opts->step; /* after a step shortened to an edge, the fixed step again */
        }
        if (layer) {
            const double f = layer_edge_fraction(ray, opts, layer, phi, y, y1, h_try);
            if (f < 1.0) { /* retry ending on the slab's edge */
                h = f * h_try;
                continue;
            }
        }

        if (y1.u >= 0.5) {
            res->hit = UMB_HIT_HORIZON;
            res->phi_end = phi + h_try;
            y = y1;
            break;
        }
        if (y1.u <= 0.0) {
            /* Escape: Newton on the step length s for u(phi + s) = 0, each iterate one step. */
            double s = h_try * y.u / (y.u - y1.u);
            umb_binet_state ys = y1;
            for (int it = 0; it < 6; it++) {
                ys = plain_step(opts->method, y, s);
                res->steps++;
                if (!(ys.w < 0.0))
                    break;
                const double ds = -ys.u / ys.w;
                s += ds;
                if (fabs(ds) < 1e-15 * (1.0 + s))
                    break;
            }
            phi += s;
            y = ys;
            y.u = 0.0;
            res->hit = UMB_HIT_SKY;
            res->phi_end = phi;
            umb_ray_point(ray, phi, res->dir);
            res->dir_valid = 1;
            break;
        }
        if (y.w > 0.0 && y1.w <= 0.0)
            passed_periapsis = 1;
        /* Midpoint state from the cubic Hermite interpolant (u' = w, w' = u(3u - 1) known) */
        const double d0 = umb_binet_rhs(y).w, d1 = umb_binet_rhs(y1).w;
        const double wm = umb_hermite_mid(h_try, y.w, d0, y1.w, d1);
        const double um = umb_hermite_mid(h_try, y.u, y.w, y1.u, y1.w);
        const double G0 = G, G_const0 = G_const, s_leg0 = s_leg;
        if (timed) {
            /* Simpson's rule on dG/dphi = b / (1 + s b w) */
            const double b = ray->b, sb = s_leg * b;
            const double f0 = 1.0 + sb * y.w, fm = 1.0 + sb * wm, f1 = 1.0 + sb * y1.w;
            if (f0 > 1e-12 && fm > 1e-12 && f1 > 1e-12)
                G += h_try / 6.0 * (b / f0 + 4.0 * b / fm + b / f1);
            else
                G_ok = 0; /* not on a ray that reaches a disk */
            if (s_leg * y1.w < 0.0) { /* a turning point in the step: the next leg */
                const double r1 = 1.0 / y1.u;
                G_const -= 2.0 * s_leg * (r1 + 2.0 * log(r1 / 2.0 - 1.0));
                s_leg = -s_leg;
            }
        }
        if (layer) {
            /* Simpson's rule on the Gaussian; the step cap keeps |dz| <= 0.4 H */
            const double H = layer->thickness;
            const double col =
                umb_slab_simpson(h_try, layer_density(ray, opts, H, phi, y.u),
                                 layer_density(ray, opts, H, phi + 0.5 * h_try, um),
                                 layer_density(ray, opts, H, phi + h_try, y1.u));
            if (col > 0.0) {
                umb_layer_segment seg;
                double p[3];
                seg.r = 1.0 / um;
                umb_ray_point(ray, phi + 0.5 * h_try, p);
                seg.z = p[2] * seg.r;
                seg.azimuth = atan2(p[1], p[0]);
                seg.outgoing = wm < 0.0;
                seg.column = col;
                seg.order = res->order;
                seg.time_valid = timed && G_ok;
                seg.r_ends[0] = 1.0 / y.u;
                seg.r_ends[1] = 1.0 / y1.u;
                /* each end in its own leg's form (they agree at a turning point) */
                seg.t_ends[0] =
                    seg.time_valid ? emission_time(G0, G_const0, s_leg0, seg.r_ends[0]) : 0.0;
                seg.t_ends[1] =
                    seg.time_valid ? emission_time(G, G_const, s_leg, seg.r_ends[1]) : 0.0;
                seg.t_emit = 0.5 * (seg.t_ends[0] + seg.t_ends[1]);
                if (umb_slab_report(layer, &seg, res)) {
                    res->phi_end = phi + 0.5 * h_try;
                    r_end = fmin(seg.r, 1.0 / y1.u);
                    if (y.w > 0.0 && y1.w <= 0.0)
                        passed_periapsis = 1;
                    y = y1;
                    break;
                }
            }
        }
        phi += h_try;
        y = y1;
        h = h_next;

        if (to_cross) {
            const double r = 1.0 / y.u;
            if (!layer && opts->disk && r >= opts->r_in && r <= opts->r_out) {
                res->hit = UMB_HIT_DISK;
                res->r_hit = r;
                res->phi_end = phi;
                res->outgoing_at_hit = y.w < 0.0;
                r_end = r;
                if (timed && G_ok) {
                    res->t_emit = emission_time(G, G_const, s_leg, r);
                    res->time_valid = 1;
                }
                break;
            }
            res->order++;
            phi_cross += UMB_PI;
        }
        const int beyond_disk = !opts->disk || y.u < u_out;
        if (!opts->need_escape && y.w < 0.0 && y.u < 1.0 / 3.0 && beyond_disk) {
            res->hit = UMB_HIT_SKY;
            res->phi_end = phi;
            break;
        }
    }

    /* rmin: the ray is monotonic in r between its ends except at a periapsis, whose radius
     * follows exactly from b. */
    if (res->hit == UMB_HIT_HORIZON) {
        res->rmin = UMB_SCHW_HORIZON;
    } else {
        double rmin = fmin(res->rmin, r_end);
        if (passed_periapsis)
            rmin = fmin(rmin, umb_schw_periapsis(ray->b));
        res->rmin = rmin;
    }
    const double b2 = ray->b * ray->b;
    res->drift = fabs(b2 * (y.w * y.w + y.u * y.u * (1.0 - 2.0 * y.u)) - 1.0);
    set_hit_azimuth(ray, res);
}
