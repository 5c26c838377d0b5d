/*
 * test_elliptic.c - Carlson's R_F, R_C, R_J, R_D and the Jacobi functions against published
 * values and exact identities.
 *
 * References: the test values of Carlson (1995, section 3, quoted to 14 digits, also DLMF
 * 19.20 and 19.36), homogeneity and equal-argument values (DLMF 19.20.1-19.20.6), the sum rule
 * for R_D (DLMF 19.21.7), Legendre's relation (DLMF 19.7.1 / 19.21.1), complete integrals of
 * the third kind at m = 0 and the n <-> m/n relation (DLMF 19.6.5, 19.7.9), and the Jacobi
 * identities sn^2 + cn^2 = 1, dn^2 + m sn^2 = 1 and F(am w) = w (DLMF 22.6.1, 22.16.1).
 * Tolerances: the published values carry 14 significant digits (so 2e-13 relative covers their
 * rounding); identities are exact, so 4e-15 relative (a few ulps) unless noted.
 */
#include <math.h>

#include "check.h"
#include "physics/constants.h"
#include "physics/elliptic.h"

#define REL(got, want, rel) CHECK_NEAR(got, want, (rel) * fabs(want))

static void test_published_values(void)
{
    REL(umb_carlson_rf(1.0, 2.0, 0.0), 1.3110287771461, 2e-13);
    REL(umb_carlson_rf(2.0, 3.0, 4.0), 0.58408284167715, 2e-13);
    REL(umb_carlson_rc(0.0, 0.25), UMB_PI, 4e-15);
    REL(umb_carlson_rc(2.25, 2.0), log(2.0), 4e-15);
    REL(umb_carlson_rc(0.25, -2.0), log(2.0) / 3.0, 4e-15); /* Cauchy principal value */
    REL(umb_carlson_rj(0.0, 1.0, 2.0, 3.0), 0.77688623778582, 2e-13);
    REL(umb_carlson_rj(2.0, 3.0, 4.0, 5.0), 0.14297579667157, 2e-13);
    REL(umb_carlson_rd(0.0, 2.0, 1.0), 1.7972103521034, 2e-13);
    REL(umb_carlson_rd(2.0, 3.0, 4.0), 0.16510527294261, 2e-13);
}

static void test_identities(void)
{
    const double xs[] = {1e-8, 0.3, 1.0, 7.5, 1e6};
    for (int i = 0; i < 5; i++) {
        const double x = xs[i];
        REL(umb_carlson_rf(x, x, x), 1.0 / sqrt(x), 4e-15);
        REL(umb_carlson_rc(x, x), 1.0 / sqrt(x), 4e-15);
        REL(umb_carlson_rj(x, x, x, x), 1.0 / (x * sqrt(x)), 4e-15);
        REL(umb_carlson_rd(x, x, x), 1.0 / (x * sqrt(x)), 4e-15);
        /* homogeneity: R_F of degree -1/2, R_J of degree -3/2 */
        REL(umb_carlson_rf(x, 2.0 * x, 3.0 * x), umb_carlson_rf(1.0, 2.0, 3.0) / sqrt(x), 1e-14);
        REL(umb_carlson_rj(x, 2.0 * x, 3.0 * x, 4.0 * x),
            umb_carlson_rj(1.0, 2.0, 3.0, 4.0) / (x * sqrt(x)), 1e-14);
    }
    /* R_C(x, y) = R_F(x, y, y); R_D(x, y, z) = R_J(x, y, z, z); sum rule of R_D */
    const double t[][3] = {{0.0, 0.5, 2.0}, {1e-3, 1.0, 30.0}, {4.0, 1e-6, 0.2}, {9.0, 9.1, 9.2}};
    for (int i = 0; i < 4; i++) {
        const double x = t[i][0], y = t[i][1], z = t[i][2];
        REL(umb_carlson_rc(x + 0.1, y), umb_carlson_rf(x + 0.1, y, y), 1e-14);
        REL(umb_carlson_rd(x, y, z), umb_carlson_rj(x, y, z, z), 1e-14);
        if (x > 0.0)
            REL(umb_carlson_rd(x, y, z) + umb_carlson_rd(y, z, x) + umb_carlson_rd(z, x, y),
                3.0 / sqrt(x * y * z), 1e-14);
    }
}

/* K(m), E(m) and Pi(n|m) from Carlson's forms (DLMF 19.25.1, 19.25.2). */
static double ell_k(double m) { return umb_carlson_rf(0.0, 1.0 - m, 1.0); }
static double ell_e(double m)
{
    return ell_k(m) - m / 3.0 * umb_carlson_rd(0.0, 1.0 - m, 1.0);
}
static double ell_pi(double n, double m)
{
    return ell_k(m) + n / 3.0 * umb_carlson_rj(0.0, 1.0 - m, 1.0, 1.0 - n);
}

static void test_complete_integrals(void)
{
    /* Legendre's relation E K' + E' K - K K' = pi/2 */
    const double ms[] = {1e-12, 0.01, 0.3, 0.5, 0.9, 0.999999, 1.0 - 1e-13};
    for (int i = 0; i < 7; i++) {
        const double m = ms[i], m1 = 1.0 - m;
        const double k = ell_k(m), kp = ell_k(m1), e = ell_e(m), ep = ell_e(m1);
        CHECK_NEAR(e * kp + ep * k - k * kp, 0.5 * UMB_PI, 2e-14 * k * kp);
    }
    /* Pi(n|0) = pi / (2 sqrt(1 - n)), n -> 1 included (R_J with a small p) */
    const double ns[] = {-5.0, -0.5, 0.2, 0.9, 1.0 - 1e-8, 1.0 - 1e-14};
    for (int i = 0; i < 6; i++)
        REL(ell_pi(ns[i], 0.0), 0.5 * UMB_PI / sqrt(1.0 - ns[i]), 1e-14);
    /* Pi(n|m) + Pi(m/n|m) = K + (pi/2) sqrt(n / ((1 - n)(n - m))) for m < n < 1 */
    const double pairs[][2] = {{0.5, 0.2}, {0.9, 0.8}, {0.99, 0.1}, {0.3, 0.29}};
    for (int i = 0; i < 4; i++) {
        const double n = pairs[i][0], m = pairs[i][1];
        const double want = ell_k(m) + 0.5 * UMB_PI * sqrt(n / ((1.0 - n) * (n - m)));
        REL(ell_pi(n, m) + ell_pi(m / n, m), want, 2e-14);
    }
}

static void test_jacobi(void)
{
    const double ms[] = {0.0, 1e-10, 0.2, 0.7, 0.99, 1.0 - 1e-12, 1.0};
    double worst = 0.0;
    for (int i = 0; i < 7; i++) {
        const double m = ms[i], m1 = 1.0 - m;
        const double kk = m1 > 0.0 ? umb_carlson_rf(0.0, m1, 1.0) : INFINITY;
        for (int j = -20; j <= 40; j++) {
            const double w = 0.37 * j;
            double sn, cn, dn;
            umb_jacobi(w, m, m1, kk, &sn, &cn, &dn);
            CHECK_NEAR(sn * sn + cn * cn, 1.0, 4e-16 * 4);
            CHECK_NEAR(dn * dn + m * sn * sn, 1.0, 4e-16 * 4);
            /* F(am w) = w on (0, K): sn R_F(cn^2, dn^2, 1). Rounding sn, cn, dn by one ulp
             * moves F by about ulp / (cn dn) (dF/d(sn) = 1/(cn dn)), which near K at m -> 1 is
             * far more than an ulp of w: the tolerance is that conditioning. */
            if (w > 0.0 && w < kk) {
                const double f = sn * umb_carlson_rf(cn * cn, dn * dn, 1.0);
                const double cond = w + 1.0 / (fabs(cn) * dn);
                CHECK_NEAR(f, w, 1e-15 * cond);
                worst = fmax(worst, fabs(f - w) / cond);
            }
        }
        if (isfinite(kk)) { /* the quarter period: sn K = 1, cn K = 0, dn K = k' */
            double sn, cn, dn;
            umb_jacobi(kk, m, m1, kk, &sn, &cn, &dn);
            CHECK_NEAR(sn, 1.0, 4e-16);
            CHECK_NEAR(cn, 0.0, 4e-16);
            CHECK_NEAR(dn, sqrt(m1), 4e-16);
        }
    }
    printf("jacobi: worst |F(am w) - w| / (w + 1/(cn dn)) = %.2g\n", worst);
}

/* umb_carlson_rdj against separate umb_carlson_rd / umb_carlson_rj calls, over the argument
 * ranges the orbits use (x = cn^2, y = dn^2 in [0, 1] with at most one zero, z = 1, p in
 * (0, 2]) and spread-out ones (a deterministic grid). */
static void test_joint(void)
{
    double worst = 0.0;
    int n = 0;
    for (int i = 0; i < 12; i++)
        for (int j = 0; j < 12; j++)
            for (int k = 0; k < 12; k++) {
                const double x = i == 0 ? 0.0 : pow(10.0, -12.0 + i), y = 1e-9 + j / 11.0;
                const double z = k % 3 == 0 ? 1.0 : 0.3 + k;
                const double p[3] = {pow(10.0, -8.0 + k), 0.05 + 0.17 * j, 2.0 - 0.15 * i};
                for (int m = 1; m <= UMB_RDJ_MAX; m++) {
                    double rd, rj[UMB_RDJ_MAX];
                    umb_carlson_rdj(x, y, z, m, p, m == 2 ? NULL : &rd, rj);
                    if (m != 2) {
                        const double want = umb_carlson_rd(x, y, z);
                        worst = fmax(worst, fabs(rd / want - 1.0));
                    }
                    for (int q = 0; q < m; q++) {
                        const double want = umb_carlson_rj(x, y, z, p[q]);
                        worst = fmax(worst, fabs(rj[q] / want - 1.0));
                    }
                    n++;
                }
            }
    CHECK(worst < 1e-14);
    printf("joint R_D/R_J: %d calls, worst relative difference from separate calls %.2g\n", n,
           worst);
}

int main(void)
{
    test_published_values();
    test_identities();
    test_complete_integrals();
    test_jacobi();
    test_joint();
    CHECK_DONE();
}
