/*
 * spacetime.h - one interface in front of the metric's tracers: one ray type, one trace call.
 *
 * A spacetime is Schwarzschild (spin 0) or Kerr (spin != 0). A backward ray is a tagged union
 * (umb_geo_ray) of the variant's own initial data, the orbit-plane ray of geodesic.h or the
 * Mino-time ray of kerr.h, and umb_spacetime_trace switches on the tag: no function pointer, no
 * copy, so the spin-0 tracers (closed form, dopri5, rk4, seed: umb_trace) cost what they cost
 * when called directly.
 *
 * Energy normalisation. Each variant keeps its tracer's units (Schwarzschild rays E = 1 at
 * infinity, Kerr rays camera-measured energy 1); what the physics downstream needs is stated in
 * the one unit that does not depend on that choice, the energy the camera measures:
 *   e_obs    -p.u of the camera in the ray's units (Schwarzschild: the static camera's
 *            1/sqrt(1 - 2/r), 1 for the distant one; Kerr: 1),
 *   g        = e_obs / (-p.u_emitter) for any emitter (umb_disk_redshift with umb_geo_photon),
 *   E_gas    = e_obs / g, the gas-frame photon energy in the ray's units (slab optical depth:
 *            dtau = alpha0 E_gas C with the layer column C of geodesic.h),
 *   nu_inf   = e_obs / E, the camera-measured frequency per unit frequency at infinity (light
 *            from the sky; 0 for E <= 0, a photon that cannot come from infinity).
 */
#ifndef UMBRA_SPACETIME_H
#define UMBRA_SPACETIME_H

#include <stddef.h>

#include "physics/disk.h"
#include "physics/geodesic.h"
#include "physics/kerr.h"
#include "physics/kerr_exact.h"

typedef enum {
    UMB_SPACETIME_SCHWARZSCHILD = 0,
    UMB_SPACETIME_KERR = 1
} umb_spacetime_kind;

typedef struct {
    umb_spacetime_kind kind;
    double spin;              /* a/M, [-1, 1]; 0 exactly for Schwarzschild */
    double r_horizon;         /* outer horizon r+, M */
    int geometry_closed_form; /* rays that only need where they go (no disk, no time) are
                                 cheapest by the closed form whatever the render's method:
                                 Schwarzschild's is exact and ~5x cheaper than dopri5 */
} umb_spacetime;

/* A backward ray's initial data, with the camera-measured constants of the physical photon. */
typedef struct {
    umb_spacetime_kind kind;  /* which member of the union is set */
    double e_obs;             /* -p.u of the camera in the ray's units (above) */
    double nu_inf;            /* camera-measured frequency per unit frequency at infinity */
    double lambda;            /* L_z / E of the physical photon (0 for a radial ray, E <= 0) */
    union {
        umb_ray schw;         /* SCHWARZSCHILD: E = 1; b = L/E, K = b^2 */
        umb_kerr_ray kerr;    /* KERR: (E, L_z, Q) with the camera's energy 1 */
    };
} umb_geo_ray;

/* Spin 0 gives Schwarzschild, anything else Kerr. */
void umb_spacetime_init(umb_spacetime *st, double spin);

/* The inner disk edge the tracers can use: a Kerr edge at the horizon itself is moved just
 * outside it (r+ (1 + UMB_KERR_CAPTURE_EPS)), where the Kerr tracer stops (kerr.h). */
double umb_spacetime_disk_inner(const umb_spacetime *st, double inner);

/* The photon's constants for the disk's gas kinematics (disk.h), in the ray's units. */
static inline umb_disk_photon umb_geo_photon(const umb_spacetime *st, const umb_geo_ray *r)
{
    if (r->kind == UMB_SPACETIME_SCHWARZSCHILD)
        return (umb_disk_photon){1.0, r->lambda, r->schw.b * r->schw.b, r->e_obs};
    const umb_kerr_ray *k = &r->kerr;
    return (umb_disk_photon){k->e, k->lz, umb_disk_carter_k(st->spin, k->e, k->lz, k->q),
                             r->e_obs};
}

/*
 * Traces one ray by opts->method: Schwarzschild by umb_trace (analytic, dopri5, rk4, seed);
 * Kerr by the closed form (kerr_exact.h) for UMB_INTEGRATOR_ANALYTIC, falling back to dopri5 at
 * opts->tolerance for a ray it does not cover (E <= 0, |a| = 1, ...), else by dopri5.
 * Returns 1 for such a fallback, else 0. Pure, allocation-free, thread-safe.
 */
static inline int umb_spacetime_trace(const umb_geo_ray *r, const umb_trace_opts *o,
                                      umb_trace_result *res)
{
    if (r->kind == UMB_SPACETIME_SCHWARZSCHILD) {
        umb_trace(&r->schw, o, res);
        return 0;
    }
    if (o->method == UMB_INTEGRATOR_ANALYTIC && umb_kx_trace(&r->kerr, o, res, NULL) == 0)
        return 0;
    umb_kerr_trace(&r->kerr, o, res, NULL);
    return o->method == UMB_INTEGRATOR_ANALYTIC;
}

/* The same through a soft disk (geodesic.h, umb_layer): dopri5 or rk4 at spin 0, dopri5 with
 * spin (the scene refuses analytic with a soft disk). */
static inline void umb_spacetime_trace_layer(const umb_geo_ray *r, const umb_trace_opts *o,
                                             const umb_layer *layer, umb_trace_result *res)
{
    if (r->kind == UMB_SPACETIME_SCHWARZSCHILD)
        umb_trace_layer(&r->schw, o, layer, res);
    else
        umb_kerr_trace_layer(&r->kerr, o, layer, res, NULL);
}

#endif
