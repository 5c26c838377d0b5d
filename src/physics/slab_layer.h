/*
 * slab_layer.h - the soft disk's slab along a traced ray, shared by the tracers (geodesic.h,
 * umb_layer): how long a step may be near the slab, where a step meets the slab's radial edges,
 * Simpson's rule for the column over a step, and handing a segment to the layer.
 *
 * Each tracer describes its ray to these helpers by the same few numbers at a point: r, the
 * height over radius zc = z/r = cos(theta) and its rate dzc, dr (both per unit of the tracer's
 * own parameter), and a bound on |dzc| along the whole ray. Inline: they run at every step
 * near the slab. The measure of the column (the
 * affine parameter per unit of the tracer's parameter) stays with the tracer.
 */
#ifndef UMBRA_SLAB_LAYER_H
#define UMBRA_SLAB_LAYER_H

#include <math.h>

#include "physics/geodesic.h"
#include "physics/hermite.h"

/* Bisections of the edge landing (umb_slab_edge_fraction) in each tracer: the counts each used
 * before they shared this helper, kept so that their results stay bit for bit; either lands the
 * step to 2^-40 of its length, far inside the 1e-5 H an edge is allowed. */
#define UMB_SLAB_EDGE_BITS_BINET 50
#define UMB_SLAB_EDGE_BITS_KERR 40

/* The resolved half-height of a layer, in units of its H: max(6, layer->extent). */
static inline double umb_layer_extent(const umb_layer *layer)
{
    return layer->extent > 6.0 ? layer->extent : 6.0;
}

/*
 * The largest step from a point that keeps Simpson's rule on the slab accurate, with
 * X = umb_layer_extent (the slab is resolved where |z| < X H; the Gaussian is 1.5e-8 at 6 H):
 *  - far from the plane, zc moves at most at zc_rate (a bound on |dzc| along the ray), so the
 *    step may not bring zc into the zone |zc| < X H / r_in (the slab's angular extent, r >= r_in)
 *    faster than that (a bound, not a forecast: z can turn back toward the plane);
 *  - in the zone, |dz| <= 0.4 H per step while |z| < X H, else a step that stops about X H short
 *    of the slab; inside the slab the disk's sharp radial edges are landed on (linear forecast,
 *    crossing by at most 1e-3 H), so no Simpson step straddles one.
 * The tracer answers first where no slab can be met (no cap): u <= 0, outward beyond r_out,
 * inward inside r_in on a ray bound for the horizon.
 */
static inline double umb_slab_step_cap(const umb_layer *layer, const umb_trace_opts *opts,
                                       double r, double zc, double dzc, double dr, double zc_rate)
{
    const double H = layer->thickness, X = umb_layer_extent(layer);
    const double zone = X * H / opts->r_in;
    if (fabs(zc) > zone)
        return fmax(fabs(zc) - zone, 0.1 * zone) / zc_rate;
    const double z = zc * r;
    const double rate = fmax(fabs(dzc * r + zc * dr), fabs(dzc) * r); /* >= |dz/dparameter| */
    if (fabs(z) >= X * H)
        return rate > 0.0 ? fmax(0.4 * H, fabs(z) - X * H) / rate : INFINITY;
    double cap = INFINITY;
    const double edges[2] = {opts->r_in, opts->r_out};
    for (int e = 0; e < 2; e++)
        if ((edges[e] - r) * dr > 0.0)
            cap = fmin(cap, (fabs(edges[e] - r) + 1e-3 * H) / fabs(dr));
    return rate > 0.0 ? fmin(cap, 0.4 * H / rate) : cap;
}

/*
 * Fraction of the step (length h, from u0 to u1 with du/dparameter du0, du1 and heights zc0,
 * zc1 at its ends) at which the ray meets a radial edge of the slab (r_in or r_out), from the
 * cubic Hermite interpolant of u, to 2^-bits; 1 if none. Only steps with |z| < X H at either
 * end count, and a step starting or ending within 1e-5 H of the edge is on it (not retried):
 * the tracer retries a step shorter than 1 ending on the edge, so that Simpson's rule never
 * sees the edge's step between its nodes.
 */
static inline double umb_slab_edge_fraction(const umb_layer *layer, const umb_trace_opts *opts,
                                            double h, double u0, double du0, double zc0, double u1,
                                            double du1, double zc1, int bits)
{
    if (!(u0 > 0.0 && u1 > 0.0))
        return 1.0;
    const double H = layer->thickness, X = umb_layer_extent(layer);
    if (!(fabs(zc0 / u0) < X * H || fabs(zc1 / u1) < X * H))
        return 1.0;
    const double r0 = 1.0 / u0, r1 = 1.0 / u1, edges[2] = {opts->r_in, opts->r_out};
    double best = 1.0;
    for (int e = 0; e < 2; e++) {
        const double re = edges[e], ue = 1.0 / re;
        if (!((r0 - re) * (r1 - re) < 0.0) || fabs(r0 - re) <= 1e-5 * H ||
            fabs(r1 - re) <= 1e-5 * H)
            continue;
        const double g0 = u0 - ue;
        best = fmin(best, umb_hermite_root(g0 > 0.0 ? 1.0 : -1.0, h, g0, du0, u1 - ue, du1, bits));
    }
    return best;
}

/* The slab's Gaussian exp(-z^2 / 2H^2) at height z. */
static inline double umb_slab_gauss(double z, double H)
{
    const double x = z / H;
    return exp(-0.5 * x * x);
}

/* Simpson's rule over a step of length h from the integrand at its start, middle and end. */
static inline double umb_slab_simpson(double h, double f0, double fm, double f1)
{
    return h / 6.0 * (f0 + 4.0 * fm + f1);
}

/* Hands the segment to the layer; if the layer ends the ray, records the hit in res (hit =
 * UMB_HIT_DISK, r_hit, outgoing_at_hit, hit_azimuth, t_emit and time_valid of the segment) and
 * returns 1. The tracer sets its own end of the ray (rmin, phi_end). */
int umb_slab_report(const umb_layer *layer, const umb_layer_segment *seg, umb_trace_result *res);

#endif
