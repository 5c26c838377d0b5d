/*
 * geodesic.h - one null geodesic of Schwarzschild, traced backward from the camera.
 *
 * Spherical symmetry keeps every geodesic in a plane through the hole. In that plane, with
 * u = 1/r and the swept angle phi as parameter, the orbit obeys the Binet equation
 *     u'' + u = 3 u^2          (' = d/dphi; e.g. Chandrasekhar 1983, eq. 20.8)
 * with the first integral u'^2 + u^2 (1 - 2u) = 1/b^2. The second-order form has no square
 * roots, so turning points need no sign bookkeeping; u = 0 is reached at finite phi, so an
 * escaping ray's asymptotic direction comes out exactly; and the equatorial plane z = 0 meets
 * the orbit plane at angles known before integration (phi_1 + k pi), so disk crossings are
 * landed on exactly by shortening one step instead of being searched for.
 *
 * The plane is spanned by ex (unit vector from the hole to the start point) and ey (the unit
 * direction of motion's tangential part); the point at angle phi is r (cos phi ex + sin phi ey).
 */
#ifndef UMBRA_GEODESIC_H
#define UMBRA_GEODESIC_H

typedef enum {
    UMB_INTEGRATOR_DOPRI5,
    UMB_INTEGRATOR_RK4,
    UMB_INTEGRATOR_SEED,
    UMB_INTEGRATOR_ANALYTIC
} umb_integrator;

typedef enum {
    UMB_HIT_SKY = 0,        /* escaped to infinity */
    UMB_HIT_DISK = 1,       /* ended on the disk */
    UMB_HIT_HORIZON = 2,    /* captured */
    UMB_HIT_UNRESOLVED = 3  /* step cap reached before any of the above */
} umb_hit;

/* A backward ray's initial data. */
typedef struct {
    double ex[3], ey[3];    /* orbit-plane basis (Cartesian, hole at the origin, spin along +z) */
    double u0, w0;          /* u = 1/r and w = du/dphi at phi = 0 (u0 = 0: starts at infinity) */
    double b;               /* impact parameter L/E, M (0 for a radial ray) */
    int radial;             /* 1: no tangential motion, ex alone gives the line */
} umb_ray;

/* What the tracer is asked to do. */
typedef struct {
    umb_integrator method;
    double tolerance;       /* dopri5: per-step error bound, relative and absolute */
    double step;            /* rk4: fixed step in phi, radians */
    long max_steps;         /* cap on steps (accepted + rejected) */
    int disk;               /* 1: stop at an equatorial crossing with r_in <= r <= r_out */
    double r_in, r_out;
    int need_escape;        /* 1: follow escaping rays to u = 0 (direction, crossing count) */
    double r_start;         /* seed only: r at which a ray from infinity starts its march */
    int need_time;          /* integrate the coordinate time along the ray (t_emit) */
} umb_trace_opts;

typedef struct {
    umb_hit hit;
    int order;              /* equatorial crossings before the end (disk hit: crossings before it) */
    double r_hit;           /* r of the disk crossing */
    double phi_end;         /* swept angle at the end (disk crossing, or u = 0 for an escape) */
    int outgoing_at_hit;    /* backward ray moving outward (dr/dphi > 0) at the disk crossing */
    double dir[3];          /* escape: asymptotic direction of the backward ray (unit) */
    int dir_valid;          /* dir and the crossing count are final (need_escape was set) */
    double rmin;            /* smallest r along the ray */
    long steps;             /* integrator steps taken, rejected ones included */
    double drift;           /* |b^2 (u'^2 + u^2 (1-2u)) - 1| at the end: conserved-quantity error */
    double hit_azimuth;     /* Boyer-Lindquist phi of the disk hit, radians (disk hits only) */
    double t_emit;          /* coordinate time of emission at the disk hit, relative to reception
                               (pinhole: t = 0 at the camera; distant: relative to a plane
                               wavefront, t + r* being finite); valid when time_valid */
    int time_valid;
} umb_trace_result;

/*
 * The soft disk (disk.thickness > 0): instead of stopping at the plane, a tracer given a layer
 * follows the ray through a Gaussian slab around it and reports, step by step, the column
 *     C = integral of exp(-z^2 / 2H^2) dlambda,   z = r cos(theta),
 * over the step (lambda the affine parameter of the ray's own normalisation: E = 1 in umb_trace,
 * camera-measured energy 1 in umb_kerr_trace), counted only where r_in <= r <= r_out. The
 * caller turns C into optical depth and emission (it knows the gas: C times the gas-frame
 * photon energy times the absorption coefficient is dtau, Rybicki and Lightman 1979 eq. 1.29
 * in invariant form) and answers whether the ray is finished (transmittance negligible).
 * Steps are kept short enough in the slab (|dz| <= 0.4 H) for Simpson's rule on the Gaussian
 * (slab_layer.h, shared by the tracers).
 */
typedef struct {
    double r;               /* radius at the step's midpoint, M */
    double z;               /* height above the plane there, r cos(theta), M */
    double azimuth;         /* Boyer-Lindquist phi there, radians */
    int outgoing;           /* the backward ray moves outward there (as outgoing_at_hit) */
    double column;          /* C over the step, M */
    int order;              /* equatorial crossings before the midpoint */
    double t_emit;          /* emission time at the midpoint (when time_valid; as t_emit) */
    int time_valid;
    double r_ends[2];       /* r at the step's start and end (to place a point inside it) */
    double t_ends[2];       /* emission time at both ends (when time_valid) */
} umb_layer_segment;

typedef struct {
    double thickness;       /* Gaussian scale height H, M (> 0) */
    /* Called for each step with C > 0, in order from the camera; returns 1 to end the ray. */
    int (*segment)(void *ctx, const umb_layer_segment *s);
    void *ctx;
    double extent;          /* half-height of the resolved slab in H (values below 6 mean 6):
                               where the caller's absorption is negligible, sqrt(2 ln(tau/eps)) */
} umb_layer;

/* Resets every field: unresolved, nothing met, rmin = the start radius 1/u0 (INFINITY for 0).
 * Shared by the tracers (Binet, closed form, seed, Kerr) so none leaves a field unset. */
void umb_trace_result_reset(umb_trace_result *res, double u0);

/* Traces one ray. Pure function of its arguments; allocation-free, thread-safe. */
void umb_trace(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res);

/* The same through a soft disk (dopri5 and rk4 only; layer may be NULL: umb_trace). The ray
 * is not stopped by the plane: its crossings are counted, its segments reported to the layer;
 * it ends on the horizon, at infinity, or when the layer says so (then hit = UMB_HIT_DISK with
 * r_hit, hit_azimuth, outgoing_at_hit and t_emit of that last segment). */
void umb_trace_layer(const umb_ray *ray, const umb_trace_opts *opts, const umb_layer *layer,
                     umb_trace_result *res);

/* First swept angle phi > 0 at which the orbit plane meets z = 0, or -1 if the orbit lies in
 * the plane; the later crossings follow every pi. */
double umb_ray_first_crossing(const umb_ray *ray);

/* Position direction at swept angle phi (unit): cos phi ex + sin phi ey. */
void umb_ray_point(const umb_ray *ray, double phi, double out[3]);

#endif
