/* slab_layer.c - the soft disk's slab along a traced ray (see slab_layer.h). */
#include "physics/slab_layer.h"

#include "physics/hermite.h"

double umb_layer_extent(const umb_layer *layer)
{
    return layer->extent > 6.0 ? layer->extent : 6.0;
}

double umb_slab_step_cap(const umb_layer *layer, const umb_trace_opts *opts, double r, double zc,
                         double dzc, double dr, double zc_rate)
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

double umb_slab_edge_fraction(const umb_layer *layer, const umb_trace_opts *opts, double h,
                              double u0, double du0, double zc0, double u1, double du1,
                              double zc1, int bits)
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

int umb_slab_report(const umb_layer *layer, const umb_layer_segment *seg, umb_trace_result *res)
{
    if (!layer->segment(layer->ctx, seg))
        return 0;
    res->hit = UMB_HIT_DISK;
    res->r_hit = seg->r;
    res->outgoing_at_hit = seg->outgoing;
    res->hit_azimuth = seg->azimuth;
    res->t_emit = seg->time_valid ? seg->t_emit : 0.0;
    res->time_valid = seg->time_valid;
    return 1;
}
