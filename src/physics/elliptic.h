/*
 * elliptic.h - Carlson's symmetric elliptic integrals and the Jacobi elliptic functions.
 *
 * The closed-form photon orbits (analytic.c for Schwarzschild, kerr_exact.c for Kerr) are
 * incomplete elliptic integrals of the first, second and third kinds and their inverses. Every
 * Legendre form reduces to Carlson's R_F, R_D, R_J (with R_C for their degenerate cases), which
 * are symmetric, homogeneous and computed by duplication to full double precision for all
 * arguments used here (Carlson 1995; DLMF 19.16, 19.25, 19.36).
 */
#ifndef UMBRA_ELLIPTIC_H
#define UMBRA_ELLIPTIC_H

/* Carlson's symmetric integral R_F(x, y, z) = 1/2 int_0^inf dt / sqrt((t+x)(t+y)(t+z)) for
 * x, y, z >= 0, at most one of them zero (Carlson 1995, algorithm 1; DLMF 19.16.1, 19.36.1).
 * Relative error ~ 1e-16. */
double umb_carlson_rf(double x, double y, double z);

/* R_C(x, y) = 1/2 int_0^inf dt / (sqrt(t+x) (t+y)), x >= 0, y != 0; for y < 0 the Cauchy
 * principal value (Carlson 1995, algorithm 2; DLMF 19.2.17, 19.6.15). */
double umb_carlson_rc(double x, double y);

/* R_J(x, y, z, p) = 3/2 int_0^inf dt / (sqrt((t+x)(t+y)(t+z)) (t+p)), x, y, z >= 0 with at
 * most one zero, p > 0 (Carlson 1995, algorithm 3; DLMF 19.16.2). */
double umb_carlson_rj(double x, double y, double z, double p);

/* R_D(x, y, z) = R_J(x, y, z, z), x, y >= 0 not both zero, z > 0 (Carlson 1995, algorithm 4;
 * DLMF 19.16.5). */
double umb_carlson_rd(double x, double y, double z);

/* R_D(x, y, z) (into *rd; rd may be NULL) and R_J(x, y, z, p[i]) for i < n (n <= UMB_RDJ_MAX,
 * into rj[i]) together, for the several integrals a closed-form orbit needs at one point: they
 * share the duplication of x, y, z (Carlson 1995, algorithms 3 and 4), so each after the first
 * costs about half. The same values as umb_carlson_rd and umb_carlson_rj to rounding. */
#define UMB_RDJ_MAX 3
void umb_carlson_rdj(double x, double y, double z, int n, const double *p, double *rd, double *rj);

/* Jacobi elliptic functions sn, cn, dn of argument w and parameter m = k^2 in [0, 1], with
 * m1 = 1 - m passed separately so that m -> 1 loses nothing (Abramowitz and Stegun 16.4,
 * arithmetic-geometric mean, after reduction to [0, K/2] by the quarter-period identities
 * A&S 16.8). kk is the complete integral K(m), as umb_carlson_rf(0, m1, 1) gives it. */
void umb_jacobi(double w, double m, double m1, double kk, double *sn, double *cn, double *dn);

#endif
