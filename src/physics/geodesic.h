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

/* Resets every field: unresolved, nothing met, rmin = the start radius 1/u0 (INFINITY for 0).
 * Shared by the tracers (Binet, closed form, seed, Kerr) so none leaves a field unset. */
void umb_trace_result_reset(umb_trace_result *res, double u0);

/* Traces one ray. Pure function of its arguments; allocation-free, thread-safe. */
void umb_trace(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res);

/* First swept angle phi > 0 at which the orbit plane meets z = 0, or -1 if the orbit lies in
 * the plane; the later crossings follow every pi. */
double umb_ray_first_crossing(const umb_ray *ray);

/* Position direction at swept angle phi (unit): cos phi ex + sin phi ey. */
void umb_ray_point(const umb_ray *ray, double phi, double out[3]);

#endif
