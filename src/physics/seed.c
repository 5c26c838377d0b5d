/*
 * seed.c - the seed renderer's integrator, kept as the baseline umbra measures itself against.
 *
 * The seed marches the spatial path in Cartesian "orbit-shape" coordinates under
 *     x'' = -(3/2) r_s h^2 x / r^5,   h = |x cross x'|,   r_s = 2     (Binet's equation in vector
 * form: u'' + u = 3u^2 for the plane of the orbit), with a semi-implicit (symplectic) Euler
 * update - velocity first, then position - for a fixed budget of 125 steps whose length is
 * banded on radius. The table below is the seed's, in its scene units (r_s = 0.52, so
 * 1 M = 0.26 units); the write-up gives each band's step range, and within a band the step here
 * grows linearly with radius between the listed ends.
 *
 * Two things are not the seed's: the initial coordinate velocity is the one that matches the
 * camera's local frame (so the comparison is about integration error only), and an escaping ray
 * has its remaining bending to infinity added by a tight dopri5 completion, as for every method.
 *
 * The emission time (need_time) is summed along the march's own steps, at the march's accuracy
 * (first order: 0.05 M in the default render, 0.2 M for a face-on ray from infinity; docs/aovs.md,
 * tests/test_physics.c). The shape motion sweeps the orbit angle at
 * dphi/ds = h / r^2, and dt/dphi = 1/(b u^2 (1 - 2u)) (Chandrasekhar 1983, eq. 20.8), so
 *     dt/ds = (h/b) / (1 - 2/r),
 * h/b being 1 from infinity and constant in any case (h is exactly conserved by the update), and
 * each step adds ds (h/b) times the mean of 1/(1 - 2/r) at its two ends (the trapezoid rule on
 * the march's radii; a crossing, the fraction of the step up to it). A start at infinity begins
 * on the unbent line at r_s with the regularised time of that point, t + r_* - r_*(inf) =
 * -sqrt(r_s^2 - b^2) - 2 ln(r_s/2 - 1) (the flat-space G = r_s - sqrt(r_s^2 - b^2), 8e-4 M from
 * the exact orbit's for b = 10 and r_s = 40, less r_*(r_s)), as the other methods define it
 * (geodesic.h). Most of the seed's error from infinity is rather that the unbent start puts it on
 * an orbit of slightly different b.
 */
#include <math.h>

#include "physics/geodesic.h"
#include "physics/schwarzschild.h"

#define SEED_STEPS 125
#define SEED_UNIT 0.26 /* seed scene units per M (its r_s = 0.52 is 2 M) */

void umb_trace_seed(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res);

static double lerp_band(double r, double r0, double r1, double s0, double s1)
{
    double t = (r - r0) / (r1 - r0);
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return s0 + t * (s1 - s0);
}

/* Step length in M at radius r (M) for an ingoing or outgoing ray. */
static double seed_step(double r, int outgoing)
{
    const double rs = r * SEED_UNIT; /* seed units */
    double ds;
    if (rs > 2.4)
        ds = outgoing ? lerp_band(rs, 2.4, 8.0, 0.036, 0.080)   /* default / far side */
                      : lerp_band(rs, 2.4, 8.0, 0.040, 0.280);  /* front vacuum */
    else if (rs > 1.0)
        ds = lerp_band(rs, 1.0, 2.4, 0.008, 0.022);              /* disk envelope */
    else
        ds = lerp_band(rs, 0.52, 1.0, 0.010, 0.028);             /* near horizon */
    return ds / SEED_UNIT;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* |b^2 (w^2 + u^2 (1 - 2u)) - 1| of the marched state, w = du/dphi = -v_r / (r v_t): how far the
 * march has left the orbit its constants define. */
static double seed_drift(const double x[3], const double v[3], double b)
{
    const double r = sqrt(dot3(x, x)), vr = dot3(x, v) / r;
    const double vt = sqrt(fmax(dot3(v, v) - vr * vr, 1e-300));
    const double u = 1.0 / r, w = -vr / (r * vt);
    return fabs(b * b * (w * w + u * u * (1.0 - 2.0 * u)) - 1.0);
}

/* Hands an escaping state (x, v) to a tight dopri5 run to u = 0 for the asymptotic direction. */
static void complete_escape(const double x[3], const double v[3], double b,
                            umb_trace_result *res)
{
    const double r = sqrt(dot3(x, x));
    umb_ray sub;
    for (int i = 0; i < 3; i++)
        sub.ex[i] = x[i] / r;
    const double vr = dot3(v, sub.ex);
    double t[3], tn = 0.0;
    for (int i = 0; i < 3; i++) {
        t[i] = v[i] - vr * sub.ex[i];
        tn += t[i] * t[i];
    }
    tn = sqrt(tn);
    res->hit = UMB_HIT_SKY;
    if (!(tn > 0.0)) { /* radial: goes straight out */
        for (int i = 0; i < 3; i++)
            res->dir[i] = sub.ex[i];
        res->dir_valid = 1;
        return;
    }
    for (int i = 0; i < 3; i++)
        sub.ey[i] = t[i] / tn;
    sub.u0 = 1.0 / r;
    sub.w0 = -vr / (r * tn); /* du/dphi = -(dr/ds) / (r^2 dphi/ds) */
    sub.b = b;
    sub.radial = 0;
    const umb_trace_opts o = {UMB_INTEGRATOR_DOPRI5, 1e-12, 0.0, 100000, 0, 0.0, 0.0, 1, 0.0, 0};
    umb_trace_result tail;
    umb_trace(&sub, &o, &tail);
    res->steps += tail.steps;
    res->order += tail.order;
    for (int i = 0; i < 3; i++)
        res->dir[i] = tail.dir[i];
    res->dir_valid = tail.dir_valid;
}

void umb_trace_seed(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res)
{
    double x[3], v[3];
    double r_escape;
    double tb = 0.0; /* time before reception (see the top of the file) */
    if (ray->u0 > 0.0) {
        /* At the camera: position r ex, velocity with dr/(r dphi) = -w/u, unit length. */
        const double r0 = 1.0 / ray->u0;
        const double vr = -ray->w0 / ray->u0, n = sqrt(vr * vr + 1.0);
        for (int i = 0; i < 3; i++) {
            x[i] = r0 * ray->ex[i];
            v[i] = (vr * ray->ex[i] + ray->ey[i]) / n;
        }
        r_escape = fmax(r0, opts->disk ? opts->r_out : 0.0);
    } else {
        /* From infinity: the seed's camera is at a finite distance, so start on the unbent
         * incoming line where it enters the sphere r = r_start. */
        const double rs = fmax(opts->r_start, ray->b * 1.000001);
        const double d = sqrt(fmax(rs * rs - ray->b * ray->b, 0.0));
        for (int i = 0; i < 3; i++) {
            x[i] = d * ray->ex[i] + ray->b * ray->ey[i];
            v[i] = -ray->ex[i];
        }
        r_escape = rs;
        tb = -d - 2.0 * log(rs / 2.0 - 1.0);
    }
    r_escape = fmax(r_escape, UMB_SCHW_PHOTON_SPHERE);
    /* h^2 is a constant of the orbit-shape motion (central force). */
    double hv[3] = {x[1] * v[2] - x[2] * v[1], x[2] * v[0] - x[0] * v[2],
                    x[0] * v[1] - x[1] * v[0]};
    const double h2 = dot3(hv, hv);
    const int timed = opts->need_time && ray->b > 0.0;
    const double hb = timed ? sqrt(h2) / ray->b : 0.0;
    double rmin = sqrt(dot3(x, x));
    res->rmin = rmin;

    for (int step = 0; step < SEED_STEPS && res->steps < opts->max_steps; step++) {
        const double r = sqrt(dot3(x, x));
        const int outgoing = dot3(x, v) > 0.0;
        const double ds = seed_step(r, outgoing);
        const double k = -3.0 * h2 / (r * r * r * r * r);
        double xn[3];
        for (int i = 0; i < 3; i++) {
            v[i] += k * x[i] * ds; /* velocity first ... */
            xn[i] = x[i] + v[i] * ds; /* ... then position: semi-implicit Euler */
        }
        res->steps++;
        const double rn = sqrt(dot3(xn, xn));
        if (x[2] != 0.0 && (x[2] > 0.0) != (xn[2] > 0.0)) {
            /* Crossed z = 0: locate it on the straight segment, as the seed did. */
            const double t = x[2] / (x[2] - xn[2]);
            double xc[3];
            for (int i = 0; i < 3; i++)
                xc[i] = x[i] + t * (xn[i] - x[i]);
            const double rc = sqrt(dot3(xc, xc));
            if (opts->disk && rc >= opts->r_in && rc <= opts->r_out && rc > UMB_SCHW_HORIZON) {
                res->hit = UMB_HIT_DISK;
                res->r_hit = rc;
                res->hit_azimuth = atan2(xc[1], xc[0]);
                res->outgoing_at_hit = dot3(xc, v) > 0.0;
                res->rmin = fmin(rmin, rc);
                res->drift = seed_drift(x, v, ray->b);
                if (timed) {
                    const double tc =
                        tb + hb * t * ds * 0.5 * (1.0 / (1.0 - 2.0 / r) + 1.0 / (1.0 - 2.0 / rc));
                    if (isfinite(tc)) {
                        res->t_emit = -tc; /* emitted a time tc before it is received */
                        res->time_valid = 1;
                    }
                }
                return;
            }
            res->order++;
        }
        for (int i = 0; i < 3; i++)
            x[i] = xn[i];
        if (timed && rn > UMB_SCHW_HORIZON)
            tb += hb * ds * 0.5 * (1.0 / (1.0 - 2.0 / r) + 1.0 / (1.0 - 2.0 / rn));
        rmin = fmin(rmin, rn);
        if (rn <= UMB_SCHW_HORIZON) {
            res->hit = UMB_HIT_HORIZON;
            res->rmin = UMB_SCHW_HORIZON;
            res->drift = seed_drift(x, v, ray->b);
            return;
        }
        if (rn > r_escape && dot3(x, v) > 0.0) {
            res->rmin = rmin;
            const double drift = seed_drift(x, v, ray->b);
            complete_escape(x, v, ray->b, res);
            res->drift = drift; /* the march's drift, not the tight completion's */
            return;
        }
    }
    res->rmin = rmin;
    /* Budget spent. Outgoing beyond the photon sphere the ray is sure to escape (as the seed
     * assumed when it sampled the sky with the last direction); otherwise it is unresolved. */
    const double r = sqrt(dot3(x, x));
    const double drift = seed_drift(x, v, ray->b);
    if (dot3(x, v) > 0.0 && r > UMB_SCHW_PHOTON_SPHERE && (!opts->disk || r > opts->r_out)) {
        complete_escape(x, v, ray->b, res);
        res->drift = drift;
        return;
    }
    res->hit = UMB_HIT_UNRESOLVED;
    res->drift = drift;
}
