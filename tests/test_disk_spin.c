/*
 * test_disk_spin.c - the one disk implementation (disk.h) across spins: at a = 0 and a -> 0 it
 * gives the Schwarzschild closed forms (written out here from the textbook, not from disk.c),
 * and at a = 0.9 and -0.5 the values the separate Kerr disk module gave before it was merged
 * (numbers printed by that code, kept as regression references).
 */
#include <math.h>

#include "check.h"
#include "physics/constants.h"
#include "physics/disk.h"

/* Novikov-Thorne flux of a Schwarzschild hole with zero torque at the ISCO (r = 6), Page and
 * Thorne (1974) eq. 15n at a = 0, where the roots of x^3 - 3x are 0 and +-sqrt(3):
 *   F = 3 / (8 pi r^3 (1 - 3/r)) [1 - sqrt(6/r) + sqrt(3/(4r)) ln(Y)],
 *   Y = (sqrt(r) + sqrt(3)) (sqrt(6) - sqrt(3)) / ((sqrt(r) - sqrt(3)) (sqrt(6) + sqrt(3))). */
static double nt_schwarzschild(double r)
{
    const double s3 = sqrt(3.0), s6 = sqrt(6.0), x = sqrt(r);
    const double ln = log((x + s3) * (s6 - s3) / ((x - s3) * (s6 + s3)));
    return 3.0 / (8.0 * UMB_PI * r * r * r * (1.0 - 3.0 / r)) *
           (1.0 - sqrt(6.0 / r) + sqrt(3.0 / (4.0 * r)) * ln);
}

/* g of a Schwarzschild photon (E = 1, lambda = L_z, b^2 = K) from a camera at infinity: circular
 * gas outside r = 6, g = sqrt(1 - 3/r) / (1 - lambda r^-1.5) (Cunningham 1975); inside it the
 * gas plunges with the ISCO's E = sqrt(8/9), L = 2 sqrt(3): u^t = E/f, u^phi = L/r^2,
 * u^r = -sqrt(E^2 - f (1 + L^2/r^2)), and the photon's p_r = +-sqrt(1 - b^2 f/r^2) / f. */
static double g_schwarzschild(double r, double lambda, double b, int outgoing)
{
    if (r >= 6.0)
        return sqrt(1.0 - 3.0 / r) / (1.0 - lambda * pow(r, -1.5));
    const double f = 1.0 - 2.0 / r, e = sqrt(8.0 / 9.0), l = 2.0 * sqrt(3.0);
    const double ut = e / f, uphi = l / (r * r), ur = -sqrt(e * e - f * (1.0 + l * l / (r * r)));
    const double pr = (outgoing ? 1.0 : -1.0) * sqrt(1.0 - b * b * f / (r * r)) / f;
    return 1.0 / (ut - pr * ur - lambda * uphi);
}

static void test_schwarzschild_limit(void)
{
    /* a = 0, and spins small enough to agree with it to 1e-8 (the Kerr branch of the code) */
    const double spins[3] = {0.0, 1e-10, -1e-10};
    for (int s = 0; s < 3; s++) {
        const double a = spins[s], tol = a == 0.0 ? 1e-12 : 1e-8;
        umb_disk d;
        CHECK(umb_disk_init(&d, a, UMB_FLUX_NOVIKOV_THORNE, 2.5, 100.0, 1e4) == 0);
        CHECK_NEAR(d.r_isco, 6.0, 1e-8);
        CHECK_NEAR(d.e_isco, sqrt(8.0 / 9.0), tol);
        CHECK_NEAR(d.l_isco, 2.0 * sqrt(3.0), tol);
        /* the flux and, through its peak at r = 9.5507 (a = 0), the temperature */
        const double rs[5] = {6.5, 9.0, 12.0, 30.0, 90.0};
        for (int i = 0; i < 5; i++) {
            const double f0 = nt_schwarzschild(rs[i]);
            CHECK_NEAR(umb_disk_flux(&d, rs[i]) / f0, 1.0, tol);
            CHECK_NEAR(umb_flux_novikov_thorne(a, 6.0, rs[i]) / f0, 1.0, tol);
        }
        double fpk = 0.0;
        for (double r = 9.4; r < 9.7; r += 1e-5)
            fpk = fmax(fpk, nt_schwarzschild(r));
        for (int i = 0; i < 5; i++)
            CHECK_NEAR(umb_disk_temperature(&d, rs[i]),
                       1e4 * pow(nt_schwarzschild(rs[i]) / fpk, 0.25), 1e-6 * 1e4);
        /* g and the static observer's Doppler factor, circular and plunging, both directions */
        const double radii[5] = {2.6, 4.0, 5.9, 6.5, 15.0};
        for (int i = 0; i < 5; i++)
            for (int out = 0; out < 2; out++) {
                const double r = radii[i], lambda = -2.5 + 1.3 * out, b = 4.0;
                const umb_disk_photon p = {1.0, lambda, umb_disk_carter_k(a, 1.0, lambda,
                                                                          b * b - lambda * lambda),
                                           1.0};
                double delta;
                const double g = umb_disk_redshift(&d, r, &p, out, &delta), g0 =
                    g_schwarzschild(r, lambda, b, out);
                CHECK_NEAR(g / g0, 1.0, tol);
                CHECK_NEAR(delta / (g0 / sqrt(1.0 - 2.0 / r)), 1.0, tol);
                double u[3];
                CHECK(umb_disk_gas_velocity(&d, r, u) == 0);
                CHECK(r < 6.0 ? u[1] < 0.0 : fabs(u[1]) == 0.0);
            }
        /* a camera at finite radius (e_obs != 1) scales g and leaves delta */
        const umb_disk_photon p = {1.0, 1.0, 9.0, 1.25};
        double d1, d2;
        const umb_disk_photon q = {1.0, 1.0, 9.0, 1.0};
        const double g_cam = umb_disk_redshift(&d, 8.0, &p, 1, &d1);
        CHECK_NEAR(g_cam, 1.25 * umb_disk_redshift(&d, 8.0, &q, 1, &d2), 1e-15);
        CHECK(d1 == d2);
    }
    /* the horizon itself is a valid edge with no gas orbit there: g = delta = 0 */
    umb_disk d;
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_SHAKURA_SUNYAEV, 2.0, 50.0, 1e4) == 0);
    const umb_disk_photon p = {1.0, 0.0, 1.0, 1.0};
    double delta = 1.0;
    CHECK(umb_disk_redshift(&d, 2.0, &p, 0, &delta) == 0.0 && delta == 0.0);
    CHECK(umb_disk_init(&d, 0.0, UMB_FLUX_SHAKURA_SUNYAEV, 1.999, 50.0, 1e4) != 0);
    CHECK(umb_disk_init(&d, 1.0 + 1e-12, UMB_FLUX_SHAKURA_SUNYAEV, 3.0, 50.0, 1e4) != 0);
}

/* The Kerr disk's values before the merge (printed with %.17g by that code). */
static void test_kerr_reference(void)
{
    umb_disk d;
    CHECK(umb_disk_init(&d, 0.9, UMB_FLUX_NOVIKOV_THORNE, 1.6, 100.0, 1e4) == 0);
    CHECK_NEAR(d.r_isco, 2.3208830417618866, 1e-15);
    CHECK_NEAR(d.ln_f_max, -7.9888362680946852, 1e-14);
    CHECK_NEAR(d.e_isco, 0.84424700800553587, 1e-15);
    CHECK_NEAR(d.l_isco, 2.0997847561238467, 1e-15);
    const double rs[5] = {2.5, 3.0, 5.0, 10.0, 30.0};
    const double ts[5] = {6827.7385569890184, 9676.0225141958454, 9007.7535369333564,
                          6134.5320342101859, 2972.9567682590528};
    for (int i = 0; i < 5; i++)
        CHECK_NEAR(umb_disk_temperature(&d, rs[i]), ts[i], 1e-14 * ts[i]);
    /* g and delta of photons (E, L_z, Q) = (1, 2, 5) both ways and (0.97, -3, 11) outgoing, in
     * the plunge (r = 1.8, 2) and on circular orbits (r = 3, 10) */
    const double rr[4] = {1.8, 2.0, 3.0, 10.0};
    const double g1[4][2] = {{0.61499259774794002, 0.45777793075991691},
                             {0.63977346349691888, 0.57677459578109347},
                             {0.74662251916494526, 0.74662251916494526},
                             {0.90136613767395857, 0.90136613767395857}};
    const double d1[4][2] = {{1.215578606454315, 0.9048321250961654},
                             {1.1454573364612364, 1.0326634815560765},
                             {1.0879013509006423, 1.0879013509006423},
                             {1.0039636481379581, 1.0039636481379581}};
    const double g2[4] = {0.10408530755362071, 0.15437031337071047, 0.34311541986434224,
                          0.79636793216555135};
    const double d2[4] = {0.54407489421232957, 0.58977359356690062, 0.64690563645382315,
                          0.86824300896924356};
    const umb_disk_photon p1 = {1.0, 2.0, umb_disk_carter_k(0.9, 1.0, 2.0, 5.0), 1.0};
    const umb_disk_photon p2 = {0.97, -3.0, umb_disk_carter_k(0.9, 0.97, -3.0, 11.0), 1.0};
    for (int i = 0; i < 4; i++) {
        double del;
        for (int o = 0; o < 2; o++) {
            CHECK_NEAR(umb_disk_redshift(&d, rr[i], &p1, o, &del), g1[i][o], 1e-14 * g1[i][o]);
            CHECK_NEAR(del, d1[i][o], 1e-14 * d1[i][o]);
        }
        CHECK_NEAR(umb_disk_redshift(&d, rr[i], &p2, 1, &del), g2[i], 1e-14 * g2[i]);
        CHECK_NEAR(del, d2[i], 1e-14 * d2[i]);
    }
    /* retrograde, Shakura-Sunyaev */
    CHECK(umb_disk_init(&d, -0.5, UMB_FLUX_SHAKURA_SUNYAEV, 3.0, 50.0, 5e3) == 0);
    CHECK_NEAR(d.ln_f_max, -8.2922102328843188, 1e-14);
    CHECK_NEAR(umb_disk_temperature(&d, 4.0), 4997.0795197262223, 1e-14 * 5e3);
    CHECK_NEAR(umb_disk_temperature(&d, 12.0), 3046.9281021766938, 1e-14 * 5e3);
}

int main(void)
{
    test_schwarzschild_limit();
    test_kerr_reference();
    CHECK_DONE();
}
