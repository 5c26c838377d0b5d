/* hermite.c - root landing on the cubic Hermite interpolant of a step (see hermite.h). */
#include "physics/hermite.h"

double umb_hermite_root(double s, double h, double g0, double f0, double g1, double f1, int bits)
{
    const double d0 = h * f0, d1 = h * f1;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < bits; it++) {
        const double t = 0.5 * (lo + hi);
        if (s * umb_hermite_eval(t, g0, d0, g1, d1) > 0.0)
            lo = t;
        else
            hi = t;
    }
    return hi;
}
