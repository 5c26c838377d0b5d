/* curve.c - keyframe curves: evaluation and analytic extrema (see curve.h). */
#include "scene/curve.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Fritsch and Butland (1984), eq. for non-uniform spacing as in PCHIP: with secants d0, d1
 * over h0, h1, m = (w1 + w2) / (w1/d0 + w2/d1), w1 = 2 h1 + h0, w2 = h1 + 2 h0; 0 at a local
 * extremum (d0 d1 <= 0). |m| <= 3 min(|d0|, |d1|): inside Fritsch and Carlson's (1980)
 * monotonicity region. */
static double butland_tangent(double h0, double h1, double d0, double d1)
{
    if (!(d0 * d1 > 0.0))
        return 0.0;
    const double w1 = 2.0 * h1 + h0, w2 = h1 + 2.0 * h0;
    return (w1 + w2) / (w1 / d0 + w2 / d1);
}

int umb_curve_init(umb_curve *c, const double *t, const double *v, size_t n,
                   umb_curve_interp interp)
{
    memset(c, 0, sizeof *c);
    if (n == 0)
        return -1;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(t[i]) || !isfinite(v[i]) || (i && !(t[i] > t[i - 1])))
            return -1;
    c->t = malloc(3 * n * sizeof *c->t);
    if (!c->t)
        return -1;
    c->v = c->t + n;
    c->m = c->v + n;
    memcpy(c->t, t, n * sizeof *t);
    memcpy(c->v, v, n * sizeof *v);
    c->n = n;
    c->interp = interp;
    c->m[0] = c->m[n - 1] = 0.0; /* zero slope into the holds: C1 across the ends */
    for (size_t i = 1; i + 1 < n; i++) {
        const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
        c->m[i] = butland_tangent(h0, h1, (v[i] - v[i - 1]) / h0, (v[i + 1] - v[i]) / h1);
    }
    return 0;
}

void umb_curve_free(umb_curve *c)
{
    if (c) {
        free(c->t);
        memset(c, 0, sizeof *c);
    }
}

/* The cubic Hermite segment i at s in [0, 1] (e.g. de Boor, A Practical Guide to Splines,
 * ch. IV): h00 v0 + h10 h m0 + h01 v1 + h11 h m1. */
static double hermite(const umb_curve *c, size_t i, double s)
{
    const double h = c->t[i + 1] - c->t[i];
    const double s2 = s * s, s3 = s2 * s;
    return (2.0 * s3 - 3.0 * s2 + 1.0) * c->v[i] + (s3 - 2.0 * s2 + s) * h * c->m[i] +
           (-2.0 * s3 + 3.0 * s2) * c->v[i + 1] + (s3 - s2) * h * c->m[i + 1];
}

/* Segment holding x (t_i <= x < t_{i+1}), for t_0 <= x < t_{n-1}: binary search. */
static size_t segment(const umb_curve *c, double x)
{
    size_t lo = 0, hi = c->n - 1;
    while (hi - lo > 1) {
        const size_t mid = lo + (hi - lo) / 2;
        if (c->t[mid] <= x)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

double umb_curve_eval(const umb_curve *c, double x)
{
    if (!(x > c->t[0]))
        return c->v[0];
    if (!(x < c->t[c->n - 1]))
        return c->v[c->n - 1];
    const size_t i = segment(c, x);
    const double s = (x - c->t[i]) / (c->t[i + 1] - c->t[i]);
    const double y = c->interp == UMB_CURVE_LINEAR ? c->v[i] + s * (c->v[i + 1] - c->v[i])
                                                   : hermite(c, i, s);
    /* Both interpolants stay between the segment's keys (curve.h); this only takes away the
     * last bit of rounding (180 + 3e-14 from keys at 180), so a key on a range edge holds. */
    const double lo = fmin(c->v[i], c->v[i + 1]), hi = fmax(c->v[i], c->v[i + 1]);
    return y < lo ? lo : (y > hi ? hi : y);
}

static void consider(umb_curve_extent *e, double v, double t, size_t k)
{
    if (v < e->lo) {
        e->lo = v, e->t_lo = t, e->k_lo = k;
    }
    if (v > e->hi) {
        e->hi = v, e->t_hi = t, e->k_hi = k;
    }
}

void umb_curve_range(const umb_curve *c, umb_curve_extent *out)
{
    *out = (umb_curve_extent){c->v[0], c->v[0], c->t[0], c->t[0], 0, 0};
    for (size_t i = 1; i < c->n; i++)
        consider(out, c->v[i], c->t[i], i);
    if (c->interp == UMB_CURVE_LINEAR)
        return;
    for (size_t i = 0; i + 1 < c->n; i++) {
        /* d/ds of the segment = h m0 + 6 s (1 - s) (v1 - v0) ... written as A s^2 + B s + C:
         * A = 3 (h m0 + h m1 - 2 dv), B = 2 (3 dv - 2 h m0 - h m1), C = h m0. */
        const double h = c->t[i + 1] - c->t[i], dv = c->v[i + 1] - c->v[i];
        const double p = h * c->m[i], q = h * c->m[i + 1];
        const double A = 3.0 * (p + q - 2.0 * dv), B = 2.0 * (3.0 * dv - 2.0 * p - q), C = p;
        double roots[2];
        int nr = 0;
        if (A == 0.0) {
            if (B != 0.0)
                roots[nr++] = -C / B;
        } else {
            const double disc = B * B - 4.0 * A * C;
            if (disc >= 0.0) {
                /* the cancellation-free pair (Press et al., Numerical Recipes, 5.6) */
                const double qq = -0.5 * (B + copysign(sqrt(disc), B));
                roots[nr++] = qq / A;
                if (qq != 0.0)
                    roots[nr++] = C / qq;
            }
        }
        for (int k = 0; k < nr; k++)
            if (roots[k] > 0.0 && roots[k] < 1.0)
                consider(out, hermite(c, i, roots[k]), c->t[i] + roots[k] * h, i);
    }
}
