/* vec3.h - the few 3-vector helpers the sky and the footprints share. */
#ifndef UMBRA_VEC3_H
#define UMBRA_VEC3_H

#include <math.h>

static inline double umb_dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* An orthonormal pair (e1, e2) across the unit vector d, a fixed function of d: e1 = a x d with
 * a the coordinate axis least aligned with d (never near-parallel), e2 = d x e1. */
static inline void umb_tangent_basis(const double d[3], double e1[3], double e2[3])
{
    const int ax = fabs(d[0]) < 0.6 ? 0 : (fabs(d[1]) < 0.6 ? 1 : 2);
    const double a[3] = {ax == 0, ax == 1, ax == 2};
    e1[0] = a[1] * d[2] - a[2] * d[1];
    e1[1] = a[2] * d[0] - a[0] * d[2];
    e1[2] = a[0] * d[1] - a[1] * d[0];
    const double n = sqrt(umb_dot3(e1, e1));
    for (int k = 0; k < 3; k++)
        e1[k] /= n;
    e2[0] = d[1] * e1[2] - d[2] * e1[1];
    e2[1] = d[2] * e1[0] - d[0] * e1[2];
    e2[2] = d[0] * e1[1] - d[1] * e1[0];
}

#endif
