/*
 * hermite.h - the cubic Hermite interpolant of a step from its end values and derivatives, and
 * the landing on a root inside it: the dense output of a Dormand-Prince step (dopri5.h: f(y)
 * at both ends comes with the step), used by every tracer for its midpoints and events.
 *
 * Over a step of length h with g(0) = g0, g(h) = g1, g'(0) = f0, g'(h) = f1, at the fraction
 * t in [0, 1]:  p(t) = h00(t) g0 + h10(t) h f0 + h01(t) g1 + h11(t) h f1  with the Hermite
 * basis h00 = 2t^3 - 3t^2 + 1, h10 = t^3 - 2t^2 + t, h01 = -2t^3 + 3t^2, h11 = t^3 - t^2.
 */
#ifndef UMBRA_HERMITE_H
#define UMBRA_HERMITE_H

/* p(t), with the derivatives already per unit fraction (d0 = h f0, d1 = h f1). */
static inline double umb_hermite_eval(double t, double g0, double d0, double g1, double d1)
{
    const double t2 = t * t, t3 = t2 * t;
    return (2.0 * t3 - 3.0 * t2 + 1.0) * g0 + (t3 - 2.0 * t2 + t) * d0 +
           (-2.0 * t3 + 3.0 * t2) * g1 + (t3 - t2) * d1;
}

/* p(1/2) = (g0 + g1)/2 + h (f0 - f1)/8: the midpoint of a step (Simpson's middle node). */
static inline double umb_hermite_mid(double h, double g0, double f0, double g1, double f1)
{
    return 0.5 * (g0 + g1) + h * (f0 - f1) / 8.0;
}

/*
 * The root in (0, 1] of p over the step, by bisection: s has the sign of g before the event
 * (s p > 0 there; s g1 <= 0 at the end, so a root is bracketed). Returns the upper end of the
 * final bracket (bits halvings: within 2^-bits of the root, at or past it), the first estimate
 * of an event that the tracers then refine on the solution itself or land on as it is.
 */
double umb_hermite_root(double s, double h, double g0, double f0, double g1, double f1, int bits);

#endif
