/*
 * analytic.h - the closed-form Schwarzschild photon orbit, without stepping.
 *
 * u(phi) = 1/6 + 2 P(phi - phi0; g2 = 1/12, g3 = 1/216 - 1/(4 b^2)), P the Weierstrass elliptic
 * function (Hagihara 1931; Gibbons and Vyska 2012). Gives the same umb_trace_result as the
 * numerical integrators, exactly: it is both a production method and their reference.
 *
 * The implementation (analytic.c) uses the equivalent Jacobi forms built on the roots of
 * 2u^3 - u^2 + 1/b^2 = 0 (Byrd and Friedman 1971, 233.00, 236.00, 239.00): the angle to any
 * radius is an incomplete elliptic integral of the first kind, evaluated with Carlson's R_F
 * (Carlson 1995), and the radius at a given angle (an equatorial crossing) is a Jacobi
 * function, evaluated by the arithmetic-geometric mean (Abramowitz and Stegun 16.4).
 *
 * What the result fields mean for this method (see geodesic.h for the fields themselves):
 *   steps   the number of special-function evaluations (R_F calls plus Jacobi-function calls);
 *           opts->max_steps caps it like a step count (a ray over it is UMB_HIT_UNRESOLVED).
 *           The time's own evaluations (need_time, at a disk hit) are not counted or capped:
 *           as with every tracer, the time changes no other result.
 *   t_emit  with need_time, at a disk hit: the coordinate time along the exact orbit in closed
 *           form, kerr_exact.c's at a = 0 (umb_kx_radial_time: at a = 0 t is a radial integral
 *           in Mino time, and the Mino time of the hit is phi / b), the same definition as
 *           geodesic.c's (relative to reception; from a plane wavefront for a start at
 *           infinity); ~1e-10 relative against quadrature (tests/test_analytic.c).
 *   drift   at a disk hit, |b^2 (u'^2 + u^2 (1 - 2u)) - 1| with u' from the derivative of the
 *           Jacobi form (a check of the special functions, ~1e-15); 0 at an escape or capture,
 *           whose end point is a root set exactly.
 *   need_escape is not needed: escapes always come with their exact direction, phi_end and
 *           final crossing count (dir_valid = 1), at no extra cost.
 */
#ifndef UMBRA_ANALYTIC_H
#define UMBRA_ANALYTIC_H

#include "physics/elliptic.h" /* umb_carlson_rf, umb_jacobi, still visible to includers */
#include "physics/geodesic.h"

void umb_trace_analytic(const umb_ray *ray, const umb_trace_opts *opts, umb_trace_result *res);

#endif
