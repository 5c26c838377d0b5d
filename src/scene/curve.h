/*
 * curve.h - one animated scene value: keys (t_i, v_i), held before the first and after the last.
 *
 * linear: straight segments between keys (C0).
 * smooth: the monotone piecewise cubic Hermite interpolant (Fritsch and Carlson 1980), with the
 *         interior tangents of Fritsch and Butland 1984 (a weighted harmonic mean of the two
 *         neighbouring secants, 0 where they differ in sign or one is 0; the PCHIP tangents) and
 *         0 at the first and last key, so the curve meets the holds with zero slope: C1 on the
 *         whole time axis. Between two keys it stays between their values (no overshoot), so a
 *         key at the edge of its range (inclination 0, spin 1) keeps the curve in range; a
 *         Catmull-Rom spline would swing past it.
 * umb_curve_range finds the extrema of any Hermite tangents analytically (the derivative of a
 * cubic segment is a quadratic), so the range check does not depend on that property.
 */
#ifndef UMBRA_CURVE_H
#define UMBRA_CURVE_H

#include <stddef.h>

typedef enum { UMB_CURVE_LINEAR, UMB_CURVE_SMOOTH } umb_curve_interp;

typedef struct {
    size_t n;                  /* keys, >= 1 */
    umb_curve_interp interp;
    double *t, *v, *m;         /* owned, n each: times (strictly increasing), values, tangents
                                  dv/dt at the keys (smooth only; m may be NULL for linear) */
} umb_curve;

/* Takes n keys (copied); the tangents are computed for smooth. Returns 0, or -1 when out of
 * memory or the times are not finite and strictly increasing (the caller reports which key). */
int umb_curve_init(umb_curve *c, const double *t, const double *v, size_t n,
                   umb_curve_interp interp);
void umb_curve_free(umb_curve *c);

/* Value at time x (held outside [t_0, t_{n-1}]). */
double umb_curve_eval(const umb_curve *c, double x);

/* Smallest and largest value the curve takes, with a time where each is reached and the
 * segment (key index i of [t_i, t_{i+1}], or the key itself) that reaches it. */
typedef struct {
    double lo, hi;             /* the extremes */
    double t_lo, t_hi;         /* where they are reached */
    size_t k_lo, k_hi;         /* key at the start of the segment reaching them */
} umb_curve_extent;

void umb_curve_range(const umb_curve *c, umb_curve_extent *out);

#endif
