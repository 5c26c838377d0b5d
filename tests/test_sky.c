/*
 * test_sky.c - the sky module (src/render/sky.c) against values computed independently:
 * flux integrals by quadrature on the sphere, brute-force sums over the whole catalogue,
 * Planck colours from colour.h, bilinear interpolation by hand on small EXR maps written
 * with umb_exr_write into a fresh directory under /tmp.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "io/exr.h"
#include "physics/colour.h"
#include "physics/constants.h"
#include "render/camera.h"
#include "render/sky.h"
#include "scene/scene.h"

#define TWO_PI (2.0 * UMB_PI)

static char testdir[512];

/* ---- helpers ---- */

static uint64_t rng_state = 0x1234567ull;

static double urand(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

static void random_dir(double d[3])
{
    const double z = 2.0 * urand() - 1.0, ph = TWO_PI * urand(), s = sqrt(1.0 - z * z);
    d[0] = s * cos(ph), d[1] = s * sin(ph), d[2] = z;
}

static void rot_z(const double in[3], double a, double out[3])
{
    out[0] = cos(a) * in[0] - sin(a) * in[1];
    out[1] = sin(a) * in[0] + cos(a) * in[1];
    out[2] = in[2];
}

static double rel_diff(const double a[3], const double b[3])
{
    double m = 0.0, n = 0.0;
    for (int k = 0; k < 3; k++) {
        m = fmax(m, fabs(a[k] - b[k]));
        n = fmax(n, fmax(fabs(a[k]), fabs(b[k])));
    }
    return n > 0.0 ? m / n : m;
}

/* An orthonormal pair perpendicular to the unit vector s. */
static void tangent_frame(const double s[3], double e1[3], double e2[3])
{
    const double a[3] = {fabs(s[0]) < 0.9 ? 1.0 : 0.0, fabs(s[0]) < 0.9 ? 0.0 : 1.0, 0.0};
    e1[0] = a[1] * s[2] - a[2] * s[1];
    e1[1] = a[2] * s[0] - a[0] * s[2];
    e1[2] = a[0] * s[1] - a[1] * s[0];
    const double n = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int k = 0; k < 3; k++)
        e1[k] /= n;
    e2[0] = s[1] * e1[2] - s[2] * e1[1];
    e2[1] = s[2] * e1[0] - s[0] * e1[2];
    e2[2] = s[0] * e1[1] - s[1] * e1[0];
}

/* Integral of umb_sky_rgb (or of one star, if star != NULL) over the cap of angular radius
 * R around s, by the midpoint rule on the gnomonic (tangent) plane: dOmega = da db /
 * (1 + a^2 + b^2)^(3/2), exact for the projection, so only the rule's own error remains. */
static void cap_integral(const umb_sky *sky, const umb_sky_star *star, const double s[3],
                         double R, double step, double footprint, double nu, double out[3])
{
    double e1[3], e2[3];
    tangent_frame(s, e1, e2);
    const double L = tan(R);
    const int n = (int)ceil(L / step);
    const double h = L / n;
    out[0] = out[1] = out[2] = 0.0;
    for (int i = -n; i < n; i++)
        for (int j = -n; j < n; j++) {
            const double a = (i + 0.5) * h, b = (j + 0.5) * h, r2 = a * a + b * b;
            if (r2 > L * L)
                continue;
            double d[3], rgb[3];
            for (int k = 0; k < 3; k++)
                d[k] = s[k] + a * e1[k] + b * e2[k];
            const double nrm = sqrt(1.0 + r2);
            for (int k = 0; k < 3; k++)
                d[k] /= nrm;
            if (star)
                umb_sky_star_rgb(sky, star, d, footprint, 0.0, nu, rgb);
            else
                umb_sky_rgb(sky, d, 0.0, footprint, 0.0, nu, rgb);
            const double w = h * h / (nrm * nrm * nrm);
            for (int k = 0; k < 3; k++)
                out[k] += rgb[k] * w;
        }
}

/* The radius of a star drawn with an isotropic footprint fp and the default star_radius. */
static double kernel_radius(double fp)
{
    return hypot(UMB_SKY_DEFAULT_STAR_RADIUS, fp);
}

/* What a star's flux integral must be: its solid angle times the ACEScg of a blackbody at
 * nu T (colour.h, computed here without the sky's tables). */
static void star_flux_rgb(const umb_sky_star *st, double nu, double rgb[3])
{
    double xyz[3];
    umb_blackbody_xyz(nu * st->temperature, log(st->solid_angle), xyz);
    umb_xyz_to_acescg(xyz, rgb);
}

/* The first star of the list with no other within angle sep; -1 if none. */
static int isolated(const umb_sky_star *all, int n, double sep)
{
    for (int i = 0; i < n; i++) {
        int alone = 1;
        for (int j = 0; j < n && alone; j++)
            alone = j == i || all[i].dir[0] * all[j].dir[0] + all[i].dir[1] * all[j].dir[1] +
                                      all[i].dir[2] * all[j].dir[2] < cos(sep);
        if (alone)
            return i;
    }
    return -1;
}

static int make_starfield(umb_sky *sky, unsigned seed, double density)
{
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    p.seed = seed;
    p.density = density;
    char err[512];
    if (umb_sky_init(sky, &p, err, sizeof err) != 0) {
        fprintf(stderr, "starfield init failed: %s\n", err);
        return -1;
    }
    return 0;
}

/* ---- none ---- */

static void test_none(void)
{
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    CHECK(p.model == UMB_SKY_NONE);
    umb_sky sky;
    char err[256];
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) == 0);
    CHECK(!umb_sky_active(&sky));
    /* Nothing prepared: no catalogue, no colour table, no map. */
    CHECK(sky.nlevels == 0 && sky.col == NULL && sky.nmips == 0 && sky.path == NULL);
    long work = 0;
    int nonzero = 0;
    for (int i = 0; i < 10000; i++) {
        double d[3], rgb[3] = {1, 1, 1};
        random_dir(d);
        work += umb_sky_rgb(&sky, d, 3.0, i * 1e-4, 0.0, 1.0, rgb);
        nonzero += rgb[0] != 0.0 || rgb[1] != 0.0 || rgb[2] != 0.0;
    }
    CHECK(work == 0);   /* no cell visited, no texel fetched */
    CHECK(nonzero == 0);
    double m[3];
    umb_sky_mean_rgb(&sky, 0.0, 1.0, m);
    CHECK(m[0] == 0.0 && m[1] == 0.0 && m[2] == 0.0);
    umb_sky_free(&sky);
}

/* ---- starfield ---- */

static void test_determinism(void)
{
    umb_sky a, b, c;
    if (make_starfield(&a, 7, 1000.0) || make_starfield(&b, 7, 1000.0) ||
        make_starfield(&c, 8, 1000.0))
        return;
    enum { N = 4000 };
    static double va[N][3], vb[N][3], vc[N][3], vt[N][3];
    static double dirs[N][3], fps[N];
    for (int i = 0; i < N; i++) {
        random_dir(dirs[i]);
        fps[i] = (i % 4) * 2e-3; /* point sampling and a few footprints */
    }
    int same = 1, diff_seed = 0, lit = 0;
    for (int i = 0; i < N; i++) {
        umb_sky_rgb(&a, dirs[i], 1.5, fps[i], -3.0, 1.1, va[i]);
        umb_sky_rgb(&b, dirs[i], 1.5, fps[i], -3.0, 1.1, vb[i]);
        umb_sky_rgb(&c, dirs[i], 1.5, fps[i], -3.0, 1.1, vc[i]);
        same &= memcmp(va[i], vb[i], sizeof va[i]) == 0;
        diff_seed += memcmp(va[i], vc[i], sizeof va[i]) != 0;
        lit += va[i][1] > 0.0;
    }
    CHECK(same);
    CHECK(diff_seed > N / 4);
    CHECK(lit > N / 4);
    /* Whatever thread computes a value, it is the same bits. */
#pragma omp parallel for schedule(dynamic, 7)
    for (int i = N - 1; i >= 0; i--)
        umb_sky_rgb(&a, dirs[i], 1.5, fps[i], -3.0, 1.1, vt[i]);
    CHECK(memcmp(va, vt, sizeof va) == 0);
    /* The catalogues themselves. */
    const double pole[3] = {0, 0, 1};
    umb_sky_star sa[64], sc[64];
    const int na = umb_sky_stars_near(&a, pole, 0.1, 0.0, sa, 64);
    const int nc = umb_sky_stars_near(&c, pole, 0.1, 0.0, sc, 64);
    CHECK(na > 0 && nc > 0);
    CHECK(na != nc || memcmp(sa, sc, (size_t)(na < 64 ? na : 64) * sizeof sa[0]) != 0);
    umb_sky_free(&a);
    umb_sky_free(&b);
    umb_sky_free(&c);
}

/* The catalogue's statistics: Poisson counts, Euclidean N(>F) ~ F^-3/2, log-uniform T,
 * uniform on the sphere. */
static void test_catalogue(void)
{
    umb_sky sky;
    const double D = 2000.0;
    if (make_starfield(&sky, 3, D))
        return;
    const int max = 60000;
    umb_sky_star *all = malloc((size_t)max * sizeof *all);
    const double any[3] = {1, 0, 0};
    const int n = umb_sky_stars_near(&sky, any, UMB_PI, 0.0, all, max);
    const double expect = 4.0 * UMB_PI * D;
    CHECK(n <= max);
    CHECK_NEAR(n, expect, 5.0 * sqrt(expect));
    const double f0 = UMB_SKY_MAG0_FLUX * pow(10.0, -0.4 * UMB_SKY_DEFAULT_FAINT_MAG);
    int above10 = 0, above100 = 0, north = 0, below_median = 0, bad = 0;
    for (int i = 0; i < n && i < max; i++) {
        const umb_sky_star *s = &all[i];
        bad += !(s->flux >= f0 * (1 - 1e-12)) || !(s->temperature >= UMB_SKY_T_MIN * 0.999999) ||
               !(s->temperature <= UMB_SKY_T_MAX * 1.000001) || !(s->magnitude <= 6.5 + 1e-9);
        above10 += s->flux > 10.0 * f0;
        above100 += s->flux > 100.0 * f0;
        north += s->dir[2] > 0.5;
        below_median += s->temperature < sqrt(UMB_SKY_T_MIN * UMB_SKY_T_MAX);
        if (i < 200) { /* solid angle = flux / Y(B(T)) */
            double xyz[3];
            umb_blackbody_xyz(s->temperature, 0.0, xyz);
            CHECK_NEAR(s->solid_angle * xyz[1] / s->flux, 1.0, 1e-8);
        }
    }
    CHECK(bad == 0);
    const double p10 = pow(10.0, -1.5), p100 = 1e-3;
    CHECK_NEAR(above10, n * p10, 5.0 * sqrt(n * p10));
    CHECK_NEAR(above100, n * p100, 5.0 * sqrt(n * p100) + 2);
    CHECK_NEAR(north, 0.25 * n, 5.0 * sqrt(0.1875 * n));
    CHECK_NEAR(below_median, 0.5 * n, 5.0 * sqrt(0.25 * n));
    free(all);
    umb_sky_free(&sky);
}

/* umb_sky_rgb visits every cell that matters: it equals the brute-force sum of every star of
 * the catalogue (below the blending threshold, where each star is drawn explicitly). */
static void test_brute_force(void)
{
    umb_sky sky;
    if (make_starfield(&sky, 11, 25.0))
        return;
    umb_sky_star all[1000];
    const double any[3] = {0, 1, 0};
    const int n = umb_sky_stars_near(&sky, any, UMB_PI, 0.0, all, 1000);
    CHECK(n > 200 && n < 1000);
    const double fps[] = {0.0, 1e-3, 1e-2, 0.05};
    double worst = 0.0;
    int lit = 0;
    for (int f = 0; f < 4; f++)
        for (int i = 0; i < 3000; i++) {
            double d[3], got[3], want[3] = {0, 0, 0};
            if (i < 2000 && i % 2 == 0) { /* next to a star, often: the kernel matters */
                const umb_sky_star *s = &all[i % n];
                const double r = (UMB_SKY_KERNEL_CUT + 0.5) * kernel_radius(fps[f]) * urand();
                double e1[3], e2[3];
                tangent_frame(s->dir, e1, e2);
                const double a = TWO_PI * urand();
                for (int k = 0; k < 3; k++)
                    d[k] = s->dir[k] + r * (cos(a) * e1[k] + sin(a) * e2[k]);
            } else {
                random_dir(d);
            }
            umb_sky_rgb(&sky, d, 0.0, fps[f], 0.0, 1.0, got);
            for (int s = 0; s < n; s++) {
                double one[3];
                umb_sky_star_rgb(&sky, &all[s], d, fps[f], 0.0, 1.0, one);
                for (int k = 0; k < 3; k++)
                    want[k] += one[k];
            }
            lit += want[1] > 0.0;
            worst = fmax(worst, rel_diff(got, want));
        }
    CHECK(lit > 1000);
    CHECK_NEAR(worst, 0.0, 1e-10);
    /* The awkward places: the poles, the azimuth seam phi = 0, next to them; on a sparse sky
     * with wide kernels (still below the blending threshold) so that stars reach them. */
    umb_sky sparse;
    if (make_starfield(&sparse, 9, 1.0))
        return;
    umb_sky_star few[64];
    const int nf = umb_sky_stars_near(&sparse, any, UMB_PI, 0.0, few, 64);
    const double special[][3] = {{0, 0, 1},     {0, 0, -1},    {1, 0, 0},   {1, -1e-12, 0},
                                 {1, 1e-12, 0}, {1e-4, 0, 1},  {-1e-3, 1e-3, -1},
                                 {0.3, -1e-9, 0.95}};
    const double wide[] = {0.1, 0.2, 0.25};
    worst = 0.0;
    lit = 0;
    for (int f = 0; f < 3; f++)
        for (int i = 0; i < 8; i++) {
            double got[3], want[3] = {0, 0, 0};
            umb_sky_rgb(&sparse, special[i], 0.0, wide[f], 0.0, 1.0, got);
            for (int st = 0; st < nf; st++) {
                double one[3];
                umb_sky_star_rgb(&sparse, &few[st], special[i], wide[f], 0.0, 1.0, one);
                for (int k = 0; k < 3; k++)
                    want[k] += one[k];
            }
            lit += want[1] > 0.0;
            worst = fmax(worst, rel_diff(got, want));
        }
    CHECK(lit >= 12);
    umb_sky_free(&sparse);
    CHECK_NEAR(worst, 0.0, 1e-10);
    umb_sky_free(&sky);
}

/* A star's flux (its integral over solid angle) is the same for every footprint, and equals
 * solid angle x B(T) in ACEScg; on the whole sphere too, where the kernel is curved. */
static void test_flux_conservation(void)
{
    umb_sky sky;
    if (make_starfield(&sky, 5, 5.0))
        return;
    umb_sky_star all[1000];
    const double any[3] = {0, 0, 1};
    const int n = umb_sky_stars_near(&sky, any, UMB_PI, 0.0, all, 1000);
    const int pick = isolated(all, n, 0.3); /* > 2 x (4.6 + 4) x the widest radius below */
    CHECK(pick >= 0);
    if (pick < 0)
        return;
    const umb_sky_star *st = &all[pick];
    double want[3];
    star_flux_rgb(st, 1.0, want);
    const double fps[] = {0.0, 1e-3, 5e-3, 2e-2};
    for (int f = 0; f < 4; f++) {
        const double sigma = kernel_radius(fps[f]);
        double got[3];
        cap_integral(&sky, NULL, st->dir, 4.6 * sigma, sigma / 8.0, fps[f], 1.0, got);
        CHECK_NEAR(rel_diff(got, want), 0.0, 2e-4);
    }
    /* The whole sphere, at a footprint of 0.25 rad (the kernel's cap reaches 1 rad): the sum
     * over a Fibonacci lattice (equal-area points) is the sum of every star's flux. */
    umb_sky sparse;
    if (make_starfield(&sparse, 9, 1.0))
        return;
    umb_sky_star few[64];
    const int nf = umb_sky_stars_near(&sparse, any, UMB_PI, 0.0, few, 64);
    CHECK(nf > 0 && nf < 64);
    double total[3] = {0, 0, 0};
    for (int i = 0; i < nf; i++) {
        double one[3];
        star_flux_rgb(&few[i], 1.0, one);
        for (int k = 0; k < 3; k++)
            total[k] += one[k];
    }
    const int N = 200000;
    double sum[3] = {0, 0, 0};
    for (int i = 0; i < N; i++) {
        const double z = 1.0 - (2.0 * i + 1.0) / N, ph = i * 2.39996322972865332;
        const double s = sqrt(1.0 - z * z), d[3] = {s * cos(ph), s * sin(ph), z};
        double rgb[3];
        umb_sky_rgb(&sparse, d, 0.0, 0.25, 0.0, 1.0, rgb);
        for (int k = 0; k < 3; k++)
            sum[k] += rgb[k] * 4.0 * UMB_PI / N;
    }
    CHECK_NEAR(rel_diff(sum, total), 0.0, 1e-3);
    umb_sky_free(&sparse);
    umb_sky_free(&sky);
}

/* Pixel sum of one star on a pixel grid of spacing p (gnomonic plane around +x), with the
 * star offset by (ox, oy) from a pixel centre. */
static double pixel_sum(const umb_sky *sky, const umb_sky_star *st, double p, double fp,
                        double ox, double oy)
{
    double sum = 0.0;
    for (int i = -12; i <= 12; i++)
        for (int j = -12; j <= 12; j++) {
            const double d[3] = {1.0, i * p + ox, j * p + oy};
            double rgb[3];
            umb_sky_star_rgb(sky, st, d, fp, 0.0, 1.0, rgb);
            sum += rgb[1] * p * p;
        }
    return sum;
}

/* No flicker: a star drawn with the footprint of a pixel grid (radius sqrt(pixel / pi))
 * gives nearly the same pixel sum wherever it sits between pixel centres: the first
 * harmonic of the Poisson sum is 2 exp(-2 pi^2 s^2 / p^2) = 0.37 % per axis, so the worst
 * case over both axes is ~1.5 % peak to peak. Point sampling a narrower star (a star
 * radius of 0.3 p, no footprint) twinkles. */
static void test_no_flicker(void)
{
    umb_sky sky, wide;
    if (make_starfield(&sky, 1, 100.0))
        return;
    const double p = 1e-3; /* pixel spacing, rad */
    umb_sky_params wp;
    umb_sky_params_defaults(&wp);
    wp.model = UMB_SKY_STARFIELD;
    wp.seed = 1;
    wp.density = 100.0;
    wp.star_radius = 0.3 * p;
    char err[256];
    if (umb_sky_init(&wide, &wp, err, sizeof err) != 0) {
        CHECK(0);
        umb_sky_free(&sky);
        return;
    }
    umb_sky_star st = {.dir = {1, 0, 0}, .temperature = 6000.0, .solid_angle = 1e-12};
    double lo = INFINITY, hi = 0.0, lo0 = INFINITY, hi0 = 0.0;
    for (int o = 0; o < 25; o++) {
        const double ox = (o % 5) * 0.125 * p, oy = (o / 5) * 0.125 * p; /* 0 .. half a pixel */
        const double v = pixel_sum(&sky, &st, p, p / sqrt(UMB_PI), ox, oy);
        const double v0 = pixel_sum(&wide, &st, p, 0.0, ox, oy);
        lo = fmin(lo, v), hi = fmax(hi, v);
        lo0 = fmin(lo0, v0), hi0 = fmax(hi0, v0);
    }
    CHECK(hi > 0.0);
    CHECK_NEAR((hi - lo) / hi, 0.0, 0.02);
    CHECK((hi0 - lo0) / hi0 > 0.3);
    printf("flicker: pixel-sum spread %.2f %% with the footprint, %.0f %% point-sampled\n",
           100.0 * (hi - lo) / hi, 100.0 * (hi0 - lo0) / hi0);
    umb_sky_free(&sky);
    umb_sky_free(&wide);
}

/* Drift: the sky at time t along dir is the sky at 0 along R_z(-drift t) dir, and each star
 * moves to R_z(drift t) of where it was. */
static void test_drift(void)
{
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    p.seed = 4;
    p.drift = 0.024;
    umb_sky sky;
    char err[256];
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) == 0);
    const double t = 37.0, a = -p.drift * t;
    double worst = 0.0;
    int lit = 0;
    for (int i = 0; i < 3000; i++) {
        double d[3], r[3], v1[3], v0[3];
        random_dir(d);
        rot_z(d, a, r);
        umb_sky_rgb(&sky, d, t, 2e-3, 0.0, 1.0, v1);
        umb_sky_rgb(&sky, r, 0.0, 2e-3, 0.0, 1.0, v0);
        worst = fmax(worst, rel_diff(v1, v0));
        lit += v0[1] > 0.0;
    }
    CHECK(lit > 100);
    CHECK_NEAR(worst, 0.0, 1e-9);
    const double d[3] = {0.3, 0.8, 0.2};
    umb_sky_star s0[32], s1[32];
    double dr[3];
    rot_z(d, -a, dr); /* where the stars now near d were near at 0 ... */
    const int n0 = umb_sky_stars_near(&sky, d, 0.2, 0.0, s0, 32);
    const int n1 = umb_sky_stars_near(&sky, dr, 0.2, t, s1, 32); /* ... moved to dr */
    CHECK(n0 == n1 && n0 > 0);
    for (int i = 0; i < n0 && i < 32; i++) {
        double moved[3];
        rot_z(s0[i].dir, -a, moved);
        CHECK(rel_diff(moved, s1[i].dir) < 1e-12);
        CHECK(s0[i].temperature == s1[i].temperature && s0[i].flux == s1[i].flux);
    }
    umb_sky_free(&sky);
}

/* Colour: a blackbody at the star's temperature; hotter is bluer (B/R in ACEScg), and the
 * camera's nu_obs turns T into nu_obs T. */
static void test_colour_and_blueshift(void)
{
    umb_sky sky;
    if (make_starfield(&sky, 2, 100.0))
        return;
    const double T[] = {3000, 4500, 6000, 9000, 15000, 30000};
    double prev = 0.0;
    for (int i = 0; i < 6; i++) {
        umb_sky_star st = {.dir = {0, 0, 1}, .temperature = T[i], .solid_angle = 1e-13};
        double rgb[3];
        umb_sky_star_rgb(&sky, &st, st.dir, 0.0, 0.0, 1.0, rgb);
        const double br = rgb[2] / rgb[0];
        CHECK(br > prev);
        prev = br;
        if (T[i] == 3000)
            CHECK(br < 1.0);
        if (T[i] == 30000)
            CHECK(br > 1.0);
    }
    /* nu_obs: the star is a blackbody at nu T, on the same kernel; check against colour.h. */
    const double nus[] = {0.5, 1.0, 1.02, 1.3, 3.0};
    for (int i = 0; i < 5; i++) {
        umb_sky_star st = {.dir = {0.6, 0.0, 0.8}, .temperature = 5000.0, .solid_angle = 1e-13};
        const double e = 0.5 * UMB_SKY_DEFAULT_STAR_RADIUS; /* inside the kernel */
        const double off[3] = {0.6 - 0.8 * e, 0.0, 0.8 + 0.6 * e};
        double got[3], ref[3], one[3], want[3];
        umb_sky_star_rgb(&sky, &st, off, 0.0, -2.0, nus[i], got);
        umb_sky_star_rgb(&sky, &st, off, 0.0, -2.0, 1.0, ref);
        double x1[3], xn[3];
        umb_blackbody_xyz(st.temperature, 0.0, x1);
        umb_blackbody_xyz(nus[i] * st.temperature, 0.0, xn);
        /* same kernel weight: got / ref = M XYZ(nu T) / M XYZ(T) channel by channel */
        umb_xyz_to_acescg(x1, one);
        umb_xyz_to_acescg(xn, want);
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(got[k] / ref[k], want[k] / one[k], 1e-7 * fabs(want[k] / one[k]));
    }
    /* And through umb_sky_rgb: the flux integral of a real star at nu = 1.25. */
    umb_sky_star all[2000];
    const double any[3] = {1, 0, 0};
    const int n = umb_sky_stars_near(&sky, any, UMB_PI, 0.0, all, 2000);
    CHECK(n > 0);
    const int pick = isolated(all, n < 2000 ? n : 2000, 0.01);
    CHECK(pick >= 0);
    if (pick < 0)
        return;
    const umb_sky_star *st = &all[pick];
    double got[3], want[3];
    const double sigma = kernel_radius(0.0);
    cap_integral(&sky, NULL, st->dir, 4.6 * sigma, sigma / 8.0, 0.0, 1.25, got);
    star_flux_rgb(st, 1.25, want);
    CHECK_NEAR(rel_diff(got, want), 0.0, 2e-4);
    umb_sky_free(&sky);
}

/* Large footprints: faint levels dissolve into their mean; the mean over seeds is the sky's
 * mean radiance, the value is continuous in the footprint and the work stays bounded. */
static void test_lod(void)
{
    double mean[3] = {0, 0, 0}, want[3];
    const int seeds = 40;
    for (int s = 0; s < seeds; s++) {
        umb_sky sky;
        if (make_starfield(&sky, 100 + s, 3000.0))
            return;
        double rgb[3];
        const double d[3] = {0.0, 0.6, 0.8};
        umb_sky_rgb(&sky, d, 0.0, 1.5, 0.0, 1.0, rgb);
        for (int k = 0; k < 3; k++)
            mean[k] += rgb[k] / seeds;
        if (s == 0)
            umb_sky_mean_rgb(&sky, 0.0, 1.0, want);
        umb_sky_free(&sky);
    }
    CHECK_NEAR(rel_diff(mean, want), 0.0, 0.05);

    umb_sky sky;
    if (make_starfield(&sky, 6, 1e5))
        return;
    int worst_work = 0, jumps = 0;
    for (int i = 0; i < 20; i++) {
        double d[3], prev[3] = {0, 0, 0};
        random_dir(d);
        for (int f = 0; f <= 400; f++) {
            const double fp = 1e-4 * pow(1e4, f / 400.0); /* 1e-4 .. 1 rad, 2.3 % steps */
            double rgb[3];
            const int w = umb_sky_rgb(&sky, d, 0.0, fp, 0.0, 1.0, rgb);
            worst_work = w > worst_work ? w : worst_work;
            /* above a few pixels' worth of stars the field is smooth in the footprint */
            if (f > 0 && fp > 3e-3 && rel_diff(rgb, prev) > 0.15)
                jumps++;
            memcpy(prev, rgb, sizeof prev);
        }
    }
    CHECK(jumps == 0);
    CHECK(worst_work < 1000);
    printf("lod: most work in one lookup (1e5 stars/sr, footprints 1e-4..1 rad): %d\n",
           worst_work);
    umb_sky_free(&sky);
}

/* The faint-limit exposure: a star at the faint limit then peaks at Y = 1. Y of ACEScg is
 * 0.2722287 R + 0.6740818 G + 0.0536895 B (the AP1 row of the AP1 -> XYZ matrix, ACES
 * TB-2014-004). */
static void test_faint_exposure(void)
{
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    umb_sky probe, sky;
    char err[256];
    if (umb_sky_init(&probe, &p, err, sizeof err) != 0)
        return;
    const double ln_scale = -16.0, fp = 5e-4;
    p.exposure = umb_sky_faint_exposure(&probe, fp, ln_scale);
    CHECK(p.exposure > 30.0 && p.exposure < 60.0); /* stars are faint next to a disk */
    printf("faint-limit exposure: %.2f stops over the disk's (ln_scale %g, footprint %g)\n",
           p.exposure, ln_scale, fp);
    if (umb_sky_init(&sky, &p, err, sizeof err) != 0)
        return;
    const double f0 = UMB_SKY_MAG0_FLUX * pow(10.0, -0.4 * p.faint_mag);
    double xyz[3], rgb[3];
    umb_blackbody_xyz(7000.0, 0.0, xyz);
    umb_sky_star st = {.dir = {0, 1, 0}, .temperature = 7000.0, .solid_angle = f0 / xyz[1]};
    umb_sky_star_rgb(&sky, &st, st.dir, fp, ln_scale, 1.0, rgb);
    CHECK_NEAR(0.2722287 * rgb[0] + 0.6740818 * rgb[1] + 0.0536895 * rgb[2], 1.0, 2e-4);
    umb_sky_free(&probe);
    umb_sky_free(&sky);
}

static void test_starfield_errors(void)
{
    umb_sky_params p;
    umb_sky sky;
    char err[256];
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    p.density = 0.0;
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0 && strstr(err, "sky.density"));
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    p.star_radius = 0.0;
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0 && strstr(err, "sky.star_radius"));
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    p.drift = NAN;
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0 && strstr(err, "sky.drift"));
}


/* ---- beams (anisotropic footprints) ---- */

/* The beam of semi-axes a along cos(t) e1 + sin(t) e2 and b across it, at the unit s. */
static void make_beam(const double s[3], double a, double b, double t, umb_sky_beam *beam)
{
    double e1[3], e2[3];
    tangent_frame(s, e1, e2);
    for (int k = 0; k < 3; k++) {
        beam->u[k] = a * (cos(t) * e1[k] + sin(t) * e2[k]);
        beam->v[k] = b * (-sin(t) * e1[k] + cos(t) * e2[k]);
    }
}

/* u at the unit s carried to the unit d along the great circle (parallel transport: the
 * rotation about s x d that takes s to d; Rodrigues' formula). */
static void transport(const double s[3], const double d[3], const double u[3], double out[3])
{
    double n[3] = {s[1] * d[2] - s[2] * d[1], s[2] * d[0] - s[0] * d[2],
                   s[0] * d[1] - s[1] * d[0]};
    const double sn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double cs = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
    if (!(sn > 0.0)) {
        memcpy(out, u, 3 * sizeof(double));
        return;
    }
    for (int k = 0; k < 3; k++)
        n[k] /= sn;
    const double nu = n[0] * u[0] + n[1] * u[1] + n[2] * u[2];
    const double nxu[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2],
                           n[0] * u[1] - n[1] * u[0]};
    for (int k = 0; k < 3; k++)
        out[k] = cs * u[k] + sn * nxu[k] + (1.0 - cs) * nu * n[k];
}

/* Integral of one star over a beam, on the gnomonic plane around the star with a grid
 * aligned with the beam's axes (steps of an eighth of each axis, to 4.6 of them; the kernel
 * is cut at 4): the flux the image of the star holds where the rays' beams are one beam,
 * carried along the sky (parallel transport from the star to each lookup). */
static void beam_integral(const umb_sky *sky, const umb_sky_star *st, const umb_sky_beam *beam,
                          double a, double b, double t, double out[3])
{
    double e1[3], e2[3];
    tangent_frame(st->dir, e1, e2);
    double ea[3], eb[3];
    for (int k = 0; k < 3; k++) {
        ea[k] = cos(t) * e1[k] + sin(t) * e2[k];
        eb[k] = -sin(t) * e1[k] + cos(t) * e2[k];
    }
    const double sa = hypot(a, UMB_SKY_DEFAULT_STAR_RADIUS);
    const double sb = hypot(b, UMB_SKY_DEFAULT_STAR_RADIUS);
    const double La = tan(fmin(4.6 * sa, 1.4)), Lb = tan(fmin(4.6 * sb, 1.4));
    const int na = (int)ceil(La / (sa / 8.0)), nb = (int)ceil(Lb / (sb / 8.0));
    const double ha = La / na, hb = Lb / nb;
    out[0] = out[1] = out[2] = 0.0;
    for (int i = -na; i < na; i++)
        for (int j = -nb; j < nb; j++) {
            const double x = (i + 0.5) * ha, y = (j + 0.5) * hb, r2 = x * x + y * y;
            double d[3], rgb[3];
            const double nrm = sqrt(1.0 + r2);
            for (int k = 0; k < 3; k++)
                d[k] = (st->dir[k] + x * ea[k] + y * eb[k]) / nrm;
            umb_sky_beam at;
            transport(st->dir, d, beam->u, at.u);
            transport(st->dir, d, beam->v, at.v);
            umb_sky_star_rgb_beam(sky, st, d, &at, 0.0, 1.0, rgb);
            const double w = ha * hb / (nrm * nrm * nrm);
            for (int k = 0; k < 3; k++)
                out[k] += rgb[k] * w;
        }
}

/* A star's flux is kept by every beam: round or long, thin or wide, any orientation. The
 * beam is the lookup's (as the renderer gives it); carried along the sky from one beam at
 * the star, the kernel is that beam's Gaussian in the star's equal-area projection, so the
 * integral is exact up to the quadrature (2e-4). Also: a round beam is the isotropic
 * footprint. */
static void test_beam_flux(void)
{
    /* a sparse sky (half a star per sr) with a star alone within 1 rad (the widest kernel
     * reaches 0.92 rad) */
    umb_sky sky;
    umb_sky_star all[1000];
    const double any[3] = {0, 0, 1};
    int n = 0, pick = -1;
    for (unsigned seed = 1; seed < 20 && pick < 0; seed++) {
        if (seed > 1)
            umb_sky_free(&sky);
        if (make_starfield(&sky, seed, 0.5))
            return;
        n = umb_sky_stars_near(&sky, any, UMB_PI, 0.0, all, 1000);
        pick = isolated(all, n, 1.0);
    }
    CHECK(pick >= 0);
    if (pick < 0) {
        umb_sky_free(&sky);
        return;
    }
    const umb_sky_star *st = &all[pick];
    double want[3];
    star_flux_rgb(st, 1.0, want);
    const double axes[][2] = {{1e-3, 1e-3}, {3e-3, 1e-4}, {1e-2, 3e-4}, {2e-3, 2e-5},
                              {5e-2, 1e-2}, {0.2, 0.02}};
    double worst = 0.0;
    for (int i = 0; i < 6; i++)
        for (int o = 0; o < 2; o++) {
            const double t = 0.4 + 1.1 * o;
            umb_sky_beam beam;
            make_beam(st->dir, axes[i][0], axes[i][1], t, &beam);
            double got[3];
            beam_integral(&sky, st, &beam, axes[i][0], axes[i][1], t, got);
            const double tol = 2e-4;
            CHECK_NEAR(rel_diff(got, want), 0.0, tol);
            worst = fmax(worst, rel_diff(got, want) / tol);
        }
    printf("beam flux: within %.2f of the tolerance for axis ratios 1..100, 2e-5..0.2 rad\n",
           worst);
    /* round beam = isotropic footprint (another code path for Q: c^2 / s^2) */
    double worst_iso = 0.0;
    for (int i = 0; i < 200; i++) {
        double d[3], e1[3], e2[3], a[3], b[3];
        const umb_sky_star *s = &all[i % n];
        tangent_frame(s->dir, e1, e2);
        const double r = 4.0 * 2e-3 * urand(), ang = TWO_PI * urand();
        for (int k = 0; k < 3; k++)
            d[k] = s->dir[k] + r * (cos(ang) * e1[k] + sin(ang) * e2[k]);
        umb_sky_beam beam;
        const double nd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; k++)
            d[k] /= nd;
        make_beam(d, 2e-3, 2e-3, 0.7, &beam);
        umb_sky_rgb(&sky, d, 0.0, 2e-3, 0.0, 1.0, a);
        umb_sky_rgb_beam(&sky, d, 0.0, &beam, 0.0, 1.0, b);
        if (a[1] > 0.0)
            worst_iso = fmax(worst_iso, rel_diff(a, b));
    }
    CHECK_NEAR(worst_iso, 0.0, 1e-9);
    umb_sky_free(&sky);
}

/* umb_sky_rgb_beam visits every cell that matters for long thin beams too (the search is the
 * cap of the longer axis): it equals the sum of every star's kernel over the same beam
 * (below the blending threshold: beams up to 1e-2 rad). */
static void test_beam_brute_force(void)
{
    umb_sky sky;
    if (make_starfield(&sky, 3, 40.0))
        return;
    umb_sky_star all[1000];
    const double any[3] = {0, 0, 1};
    const int n = umb_sky_stars_near(&sky, any, UMB_PI, 0.0, all, 1000);
    CHECK(n > 200 && n < 1000);
    double worst = 0.0;
    int lit = 0;
    for (int i = 0; i < 3000; i++) {
        double d[3], e1[3], e2[3], got[3], want[3] = {0, 0, 0};
        const double a = pow(10.0, -3.5 + 1.5 * urand()), b = a * pow(10.0, -2.0 * urand());
        if (i % 2 == 0) { /* next to a star, along or across the beam */
            const umb_sky_star *s = &all[i % n];
            tangent_frame(s->dir, e1, e2);
            const double r = 4.5 * a * urand(), ang = TWO_PI * urand();
            for (int k = 0; k < 3; k++)
                d[k] = s->dir[k] + r * (cos(ang) * e1[k] + sin(ang) * e2[k]);
        } else {
            random_dir(d);
        }
        const double nd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; k++)
            d[k] /= nd;
        umb_sky_beam beam;
        make_beam(d, a, b, TWO_PI * urand(), &beam);
        umb_sky_rgb_beam(&sky, d, 0.0, &beam, 0.0, 1.0, got);
        for (int s = 0; s < n; s++) {
            double one[3];
            umb_sky_star_rgb_beam(&sky, &all[s], d, &beam, 0.0, 1.0, one);
            for (int k = 0; k < 3; k++)
                want[k] += one[k];
        }
        lit += want[1] > 0.0;
        worst = fmax(worst, rel_diff(got, want));
    }
    printf("beam brute force: %d of 3000 lookups lit, worst %.1e\n", lit, worst);
    CHECK(lit > 300);
    CHECK_NEAR(worst, 0.0, 1e-10);
    /* A beam long and wide on the sky (the photon ring) over a dense catalogue: the work stays
     * bounded (the shorter axis is widened there) and the flux is still kept. */
    umb_sky dense;
    if (make_starfield(&dense, 4, 1e5))
        return;
    int most = 0;
    for (int i = 0; i < 200; i++) {
        double d[3], rgb[3];
        random_dir(d);
        umb_sky_beam beam;
        make_beam(d, pow(10.0, -2.5 + 2.0 * urand()), 1e-5, TWO_PI * urand(), &beam);
        const int w = umb_sky_rgb_beam(&dense, d, 0.0, &beam, 0.0, 1.0, rgb);
        most = w > most ? w : most;
    }
    printf("beam work: most cells in one lookup (1e5 stars/sr, 3e-3..0.3 rad x 1e-5): %d\n",
           most);
    CHECK(most < 600);
    umb_sky_free(&dense);
    umb_sky_free(&sky);
}

/* ---- map ---- */

/* Writes a w x h EXR with the given channels; values[c] is w*h floats. */
static int write_map(const char *path, int w, int h, const char *const *names, int nch,
                     float **values, const float *chroma)
{
    umb_exr_channel ch[4];
    for (int c = 0; c < nch; c++)
        ch[c] = (umb_exr_channel){.name = names[c], .data = values[c], .type = UMB_EXR_FLOAT};
    umb_exr_part part = {.name = NULL, .width = w, .height = h, .channels = ch, .nchannels = nch};
    if (chroma) {
        part.has_chromaticities = 1;
        memcpy(part.chromaticities, chroma, sizeof part.chromaticities);
    }
    char err[512];
    if (umb_exr_write(path, &part, 1, UMB_EXR_ZIP, err, sizeof err) != 0) {
        fprintf(stderr, "write %s: %s\n", path, err);
        return -1;
    }
    return 0;
}

static float texel(int c, int i, int j)
{
    return (float)(1.0 + c + 0.37 * i + 1.9 * j + 0.05 * ((i * 7 + j * 3 + c) % 5));
}

static int open_map(umb_sky *sky, const char *path, double rotation, double exposure)
{
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_MAP;
    p.map_path = path;
    p.rotation = rotation;
    p.exposure = exposure;
    char err[768];
    if (umb_sky_init(sky, &p, err, sizeof err) != 0) {
        fprintf(stderr, "map init failed: %s\n", err);
        check_failures++;
        return -1;
    }
    return 0;
}

/* Direction of map coordinates (s from the left, v from the bottom) at rotation 0. */
static void map_dir(double s, double v, double d[3])
{
    const double lon = TWO_PI * (0.5 - s), lat = UMB_PI * (v - 0.5);
    d[0] = cos(lat) * cos(lon), d[1] = cos(lat) * sin(lon), d[2] = sin(lat);
}

static void test_map_lookup(void)
{
    enum { W = 16, H = 8 };
    static float data[3][W * H];
    for (int c = 0; c < 3; c++)
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++)
                data[c][j * W + i] = texel(c, i, j);
    char path[600];
    snprintf(path, sizeof path, "%s/grid.exr", testdir);
    const char *names[3] = {"R", "G", "B"};
    float *vals[3] = {data[0], data[1], data[2]};
    if (write_map(path, W, H, names, 3, vals, NULL))
        return;
    umb_sky sky;
    if (open_map(&sky, path, 0.0, 0.0))
        return;
    CHECK(umb_sky_active(&sky) && !sky.converted);
    /* Exact at texel centres. */
    double worst = 0.0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double d[3], rgb[3], s, v;
            map_dir((i + 0.5) / W, 1.0 - (j + 0.5) / H, d);
            umb_sky_map_coords(&sky, d, 0.0, &s, &v);
            CHECK_NEAR(s, (i + 0.5) / W, 1e-12);
            CHECK_NEAR(v, 1.0 - (j + 0.5) / H, 1e-12);
            umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, rgb);
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(rgb[c] - texel(c, i, j)) / texel(c, i, j));
        }
    CHECK_NEAR(worst, 0.0, 1e-9);
    /* Bilinear between, across the seam too (x periodic). */
    worst = 0.0;
    for (int k = 0; k < 500; k++) {
        const double x = W * urand(), y = 0.5 + (H - 1) * urand(); /* between row centres */
        double d[3], rgb[3];
        map_dir(x / W, 1.0 - y / H, d);
        umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, rgb);
        const double xs = x - 0.5, ys = y - 0.5;
        const int i0 = (int)floor(xs), j0 = (int)floor(ys);
        const double fx = xs - i0, fy = ys - j0;
        const int ia = (i0 + W) % W, ib = (i0 + 1) % W, jb = j0 + 1 < H ? j0 + 1 : j0;
        for (int c = 0; c < 3; c++) {
            const double want = (1 - fy) * ((1 - fx) * texel(c, ia, j0) + fx * texel(c, ib, j0)) +
                                fy * ((1 - fx) * texel(c, ia, jb) + fx * texel(c, ib, jb));
            worst = fmax(worst, fabs(rgb[c] - want) / want);
        }
    }
    CHECK_NEAR(worst, 0.0, 1e-9);
    /* At a pole: the mean of the edge row, whatever the longitude. */
    const double north[3] = {0, 0, 1}, south[3] = {0, 0, -1};
    double pn[3], ps[3];
    umb_sky_rgb(&sky, north, 0.0, 0.0, 0.0, 1.0, pn);
    umb_sky_rgb(&sky, south, 0.0, 0.0, 0.0, 1.0, ps);
    for (int c = 0; c < 3; c++) {
        double top = 0, bottom = 0;
        for (int i = 0; i < W; i++)
            top += texel(c, i, 0) / W, bottom += texel(c, i, H - 1) / W;
        CHECK_NEAR(pn[c], top, 1e-6 * top);
        CHECK_NEAR(ps[c], bottom, 1e-6 * bottom);
    }
    /* Exposure, ln_scale and nu_obs: x exp(ln) 2^stops nu^4. */
    umb_sky bright;
    if (open_map(&bright, path, 0.0, 1.5) == 0) {
        double d[3], a[3], b[3];
        map_dir(0.3, 0.6, d);
        umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, a);
        umb_sky_rgb(&bright, d, 0.0, 0.0, -0.7, 1.1, b);
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(b[c], a[c] * exp(-0.7) * pow(2.0, 1.5) * pow(1.1, 4), 1e-12 * b[c]);
        umb_sky_free(&bright);
    }
    /* Rotation and drift turn the map about +z: sampled at R_z(rot) d it shows what the
     * unturned map shows at d. */
    umb_sky turned;
    if (open_map(&turned, path, 50.0, 0.0) == 0) {
        worst = 0.0;
        for (int k = 0; k < 200; k++) {
            double d[3], r[3], a[3], b[3];
            random_dir(d);
            rot_z(d, 50.0 * UMB_PI / 180.0, r);
            umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, a);
            umb_sky_rgb(&turned, r, 0.0, 0.0, 0.0, 1.0, b);
            worst = fmax(worst, rel_diff(a, b));
        }
        CHECK_NEAR(worst, 0.0, 1e-9);
        umb_sky_free(&turned);
    }
    umb_sky_free(&sky);
}

/* The mip chain conserves flux: a constant map stays constant at any footprint; the mean
 * over the sphere is the solid-angle mean of the base; a wide footprint sees a local mean. */
static void test_map_filtering(void)
{
    enum { W = 256, H = 128 };
    static float data[3][W * H];
    double mean[3] = {0, 0, 0}, wsum = 0.0;
    for (int j = 0; j < H; j++) {
        const double wt = cos(UMB_PI * j / H) - cos(UMB_PI * (j + 1) / H);
        for (int i = 0; i < W; i++) {
            const int checker = ((i / 2) + (j / 2)) % 2; /* 2-texel checkerboard */
            data[0][j * W + i] = 2.0f;                   /* constant channel */
            data[1][j * W + i] = checker ? 3.0f : 1.0f;  /* mean 2, period 4 texels */
            data[2][j * W + i] = (float)(1.0 + 0.5 * sin(TWO_PI * i / W) + (double)j / H);
            for (int c = 0; c < 3; c++)
                mean[c] += wt * data[c][j * W + i];
            wsum += wt;
        }
    }
    for (int c = 0; c < 3; c++)
        mean[c] /= wsum;
    char path[600];
    snprintf(path, sizeof path, "%s/filter.exr", testdir);
    const char *names[3] = {"R", "G", "B"};
    float *vals[3] = {data[0], data[1], data[2]};
    if (write_map(path, W, H, names, 3, vals, NULL))
        return;
    umb_sky sky;
    if (open_map(&sky, path, 0.0, 0.0))
        return;
    CHECK(sky.nmips == 8); /* 128, 64, ..., 1 rows */
    double m[3];
    umb_sky_mean_rgb(&sky, 0.0, 1.0, m);
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(m[c], mean[c], 1e-5 * mean[c]);
    const double texel_angle = UMB_PI / H;
    double worst_const = 0.0, worst_checker = 0.0, point_spread = 0.0;
    for (int k = 0; k < 400; k++) {
        double d[3], rgb[3];
        random_dir(d);
        if (fabs(d[2]) > 0.7) /* away from the poles for the checker's local mean */
            continue;
        for (int f = 0; f < 6; f++) {
            const double fp = texel_angle * pow(2.0, f - 1); /* 1/2 .. 16 texels */
            umb_sky_rgb(&sky, d, 0.0, fp, 0.0, 1.0, rgb);
            worst_const = fmax(worst_const, fabs(rgb[0] - 2.0));
            if (f >= 3) /* a footprint of >= 4 texels averages the 4-texel checker out */
                worst_checker = fmax(worst_checker, fabs(rgb[1] - 2.0));
        }
        umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, rgb);
        point_spread = fmax(point_spread, fabs(rgb[1] - 2.0));
    }
    CHECK_NEAR(worst_const, 0.0, 1e-5);
    CHECK_NEAR(worst_checker, 0.0, 0.15);
    CHECK(point_spread > 0.5); /* point sampling does see the checker */
    umb_sky_free(&sky);
}

/* Colour of a Rec.709 map: converted to AP1 through XYZ, no adaptation; AP1 is untouched. */

/* The map over a beam: the mip level from the shorter axis, taps along the longer. Stripes
 * across longitude (period 8 texels): a beam 8 texels long east-west and half a texel wide
 * averages them out; the same beam turned north-south keeps them (they do not change along
 * it); a round beam of 8 texels averages them too, by its level. */
static void test_map_beam(void)
{
    enum { W = 256, H = 128 };
    static float data[3][W * H];
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++)
            for (int c = 0; c < 3; c++)
                data[c][j * W + i] = (float)(1.0 + 0.5 * cos(TWO_PI * (i + 0.5) / 8.0));
    char path[600];
    snprintf(path, sizeof path, "%s/stripes.exr", testdir);
    const char *names[3] = {"R", "G", "B"};
    float *vals[3] = {data[0], data[1], data[2]};
    if (write_map(path, W, H, names, 3, vals, NULL))
        return;
    umb_sky sky;
    if (open_map(&sky, path, 0.0, 0.0))
        return;
    const double tx = UMB_PI / H; /* a texel, rad */
    double worst_across = 0.0, worst_along = 0.0, worst_round = 0.0;
    for (int k = 0; k < 40; k++) {
        /* near the equator, at texel centres and between */
        const double s = (k * 3.3 + 0.5) / W, v = 0.5 + 0.1 * (k % 5 - 2) / 5.0;
        double d[3];
        map_dir(s, v, d);
        const double lon = atan2(d[1], d[0]), lat = asin(d[2]);
        const double east[3] = {-sin(lon), cos(lon), 0.0};
        const double north[3] = {-sin(lat) * cos(lon), -sin(lat) * sin(lon), cos(lat)};
        const double len = 8.0 * tx * cos(lat), wid = 0.5 * tx * cos(lat);
        umb_sky_beam ew, ns;
        for (int c = 0; c < 3; c++) {
            ew.u[c] = len * east[c], ew.v[c] = wid * north[c];
            ns.u[c] = 8.0 * tx * north[c], ns.v[c] = wid * east[c];
        }
        double point[3], a[3], b[3], r[3];
        umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, point);
        umb_sky_rgb_beam(&sky, d, 0.0, &ew, 0.0, 1.0, a);
        umb_sky_rgb_beam(&sky, d, 0.0, &ns, 0.0, 1.0, b);
        umb_sky_rgb(&sky, d, 0.0, 8.0 * tx, 0.0, 1.0, r);
        worst_across = fmax(worst_across, fabs(a[1] - 1.0));
        worst_along = fmax(worst_along, fabs(b[1] - point[1]));
        worst_round = fmax(worst_round, fabs(r[1] - 1.0));
    }
    CHECK_NEAR(worst_across, 0.0, 0.02);
    CHECK_NEAR(worst_along, 0.0, 0.02);
    CHECK_NEAR(worst_round, 0.0, 0.05);
    printf("map over a beam (stripes of amplitude 0.5): across %.1e, along %.1e, round %.1e\n",
           worst_across, worst_along, worst_round);
    umb_sky_free(&sky);
}

static void test_map_colour(void)
{
    enum { W = 4, H = 2 };
    static float data[3][W * H];
    for (int i = 0; i < W * H; i++) {
        data[0][i] = i % 2 ? 1.0f : 1.0f;
        data[1][i] = i % 2 ? 0.0f : 1.0f; /* odd texels pure red, even white */
        data[2][i] = i % 2 ? 0.0f : 1.0f;
    }
    const float rec709[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    char path[600];
    snprintf(path, sizeof path, "%s/rec709.exr", testdir);
    const char *names[3] = {"R", "G", "B"};
    float *vals[3] = {data[0], data[1], data[2]};
    if (write_map(path, W, H, names, 3, vals, rec709))
        return;
    umb_sky sky;
    if (open_map(&sky, path, 0.0, 0.0))
        return;
    CHECK(sky.converted);
    /* Rec.709 / sRGB RGB -> XYZ (IEC 61966-2-1): white (0.9505, 1, 1.0890), red (0.4124,
     * 0.2126, 0.0193); 4 decimals. */
    const double white_xyz[3] = {0.95046, 1.0, 1.08906}, red_xyz[3] = {0.41239, 0.21264, 0.01933};
    double white[3], red[3], got[3], d[3];
    umb_xyz_to_acescg(white_xyz, white);
    umb_xyz_to_acescg(red_xyz, red);
    map_dir(0.5 / W, 1.0 - 0.5 / H, d); /* texel (0, 0): white */
    umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, got);
    CHECK_NEAR(rel_diff(got, white), 0.0, 2e-4);
    map_dir(1.5 / W, 1.0 - 0.5 / H, d); /* texel (1, 0): red */
    umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, got);
    CHECK_NEAR(rel_diff(got, red), 0.0, 2e-4);
    umb_sky_free(&sky);
    /* AP1 chromaticities: the values as they are. */
    snprintf(path, sizeof path, "%s/ap1.exr", testdir);
    if (write_map(path, W, H, names, 3, vals, umb_acescg_chromaticities))
        return;
    if (open_map(&sky, path, 0.0, 0.0))
        return;
    CHECK(!sky.converted);
    map_dir(1.5 / W, 1.0 - 0.5 / H, d);
    umb_sky_rgb(&sky, d, 0.0, 0.0, 0.0, 1.0, got);
    CHECK(got[0] == 1.0 && got[1] == 0.0 && got[2] == 0.0);
    umb_sky_free(&sky);
}

static void test_map_errors(void)
{
    umb_sky_params p;
    umb_sky sky;
    char err[768], path[600];
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_MAP;
    /* Missing file: the message names it. */
    snprintf(path, sizeof path, "%s/no-such-map.exr", testdir);
    p.map_path = path;
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0);
    CHECK(strstr(err, "no-such-map.exr") && strstr(err, "sky.map"));
    printf("missing:   %s\n", err);
    /* No path. */
    p.map_path = NULL;
    CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0 && strstr(err, "sky.map"));
    /* Not 2:1. */
    static float sq[3][10 * 10];
    const char *rgb[3] = {"R", "G", "B"};
    float *vals[3] = {sq[0], sq[1], sq[2]};
    snprintf(path, sizeof path, "%s/square.exr", testdir);
    if (write_map(path, 10, 10, rgb, 3, vals, NULL) == 0) {
        p.map_path = path;
        CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0);
        CHECK(strstr(err, "square.exr") && strstr(err, "2:1") && strstr(err, "10 x 10"));
        printf("aspect:    %s\n", err);
    }
    /* No R, G, B: the message lists what the file has. */
    const char *ya[2] = {"Y", "A"};
    static float mono[2][8 * 4];
    float *mv[2] = {mono[0], mono[1]};
    snprintf(path, sizeof path, "%s/mono.exr", testdir);
    if (write_map(path, 8, 4, ya, 2, mv, NULL) == 0) {
        p.map_path = path;
        CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0);
        CHECK(strstr(err, "mono.exr") && strstr(err, "R, G, B") && strstr(err, "Y"));
        printf("channels:  %s\n", err);
    }
    /* Not an EXR. */
    snprintf(path, sizeof path, "%s/text.exr", testdir);
    FILE *f = fopen(path, "w");
    if (f) {
        fputs("not an image\n", f);
        fclose(f);
        p.map_path = path;
        CHECK(umb_sky_init(&sky, &p, err, sizeof err) != 0 && strstr(err, "text.exr"));
        printf("not exr:   %s\n", err);
    }
}

/* stmap.R/G: the plate coordinates of the same direction on a lat-long plate centred on the
 * view. The inverse documented in docs/sky.md takes them back to the direction exactly, so a
 * plate made by sampling the map at the plate's directions, looked up at stmap(dir), gives
 * the map's value at dir; for a camera in the equatorial plane the plate is the world map
 * turned half a turn. */
static void plate_dir(const umb_camera *cam, double u, double v, double d[3])
{
    const double lon = TWO_PI * (u - 0.5), lat = UMB_PI * (v - 0.5);
    for (int k = 0; k < 3; k++)
        d[k] = cos(lat) * cos(lon) * -cam->er[k] + cos(lat) * sin(lon) * cam->eph[k] +
               sin(lat) * -cam->eth[k];
}

/* The compositor's path: a plate made from the map (each plate texel = the map along the
 * plate texel's direction), looked up bilinearly at stmap(dir) as Nuke's STMap does, gives
 * what umb_sky_rgb gives along dir, to the interpolation error of a smooth map. */
static void plate_matches_map(const umb_camera *cam)
{
    umb_sky map;
    char path[600];
    snprintf(path, sizeof path, "%s/filter.exr", testdir); /* B: a smooth pattern */
    if (open_map(&map, path, 0.0, 0.0))
        return;
    enum { PW = 1024, PH = 512 };
    float *plate = malloc(sizeof(float) * PW * PH);
    for (int j = 0; j < PH; j++)
        for (int i = 0; i < PW; i++) {
            double d[3], rgb[3];
            plate_dir(cam, (i + 0.5) / PW, 1.0 - (j + 0.5) / PH, d); /* row 0 = top, v = 1 */
            umb_sky_rgb(&map, d, 0.0, 0.0, 0.0, 1.0, rgb);
            plate[j * PW + i] = (float)rgb[2];
        }
    double worst = 0.0;
    int n = 0;
    for (int k = 0; k < 4000; k++) {
        double d[3], rgb[3], u, v;
        random_dir(d);
        umb_camera_stmap(cam, d, &u, &v);
        if (fabs(d[2]) > 0.8 || fabs(v - 0.5) > 0.33) /* away from both frames' poles */
            continue;
        const double x = u * PW - 0.5, y = (1.0 - v) * PH - 0.5;
        const int i0 = (int)floor(x), j0 = (int)floor(y);
        const double fx = x - i0, fy = y - j0;
        const int ia = (i0 + PW) % PW, ib = (i0 + 1) % PW;
        const float *r0 = plate + j0 * PW, *r1 = r0 + PW;
        const double lens = (1 - fy) * ((1 - fx) * r0[ia] + fx * r0[ib]) +
                            fy * ((1 - fx) * r1[ia] + fx * r1[ib]);
        umb_sky_rgb(&map, d, 0.0, 0.0, 0.0, 1.0, rgb);
        worst = fmax(worst, fabs(lens - rgb[2]) / rgb[2]);
        n++;
    }
    CHECK(n > 1000);
    CHECK_NEAR(worst, 0.0, 2e-3);
    printf("stmap plate vs map (inclination 60, 1024 x 512 plate): worst %.2e\n", worst);
    free(plate);
    umb_sky_free(&map);
}

static void test_stmap_relation(void)
{
    const double incl[] = {90.0, 60.0, 17.0, 0.0};
    for (int c = 0; c < 4; c++) {
        char set[64];
        snprintf(set, sizeof set, "camera.inclination=%g", incl[c]);
        const char *sets[1] = {set};
        umb_scene sc;
        char err[512];
        if (umb_scene_load(NULL, sets, 1, &sc, err, sizeof err) != 0) {
            fprintf(stderr, "scene: %s\n", err);
            check_failures++;
            return;
        }
        umb_camera cam;
        umb_camera_init(&cam, &sc);
        umb_scene_free(&sc);
        double worst = 0.0, lib = 0.0;
        for (int k = 0; k < 1000; k++) {
            double d[3], back[3], u, v, got[3];
            random_dir(d);
            umb_camera_stmap(&cam, d, &u, &v);
            plate_dir(&cam, u, v, back);
            worst = fmax(worst, rel_diff(d, back));
            umb_camera_stmap_dir(&cam, u, v, got); /* the library's inverse */
            lib = fmax(lib, rel_diff(got, back));
        }
        CHECK_NEAR(worst, 0.0, 1e-12);
        CHECK_NEAR(lib, 0.0, 1e-15);
        if (incl[c] == 90.0) { /* plate u = map s + 1/2 (mod 1), plate v = map v */
            umb_sky map;
            char path[600];
            snprintf(path, sizeof path, "%s/grid.exr", testdir);
            if (open_map(&map, path, 0.0, 0.0))
                return;
            double w2 = 0.0;
            for (int k = 0; k < 1000; k++) {
                double d[3], u, v, s, vm;
                random_dir(d);
                umb_camera_stmap(&cam, d, &u, &v);
                umb_sky_map_coords(&map, d, 0.0, &s, &vm);
                double du = fmod(u - s - 0.5 + 2.0, 1.0);
                du = fmin(du, 1.0 - du);
                w2 = fmax(w2, fmax(du, fabs(v - vm)));
            }
            CHECK_NEAR(w2, 0.0, 1e-12);
            umb_sky_free(&map);
        }
        if (incl[c] == 60.0)
            plate_matches_map(&cam);
    }
}

int main(void)
{
    snprintf(testdir, sizeof testdir, "/tmp/umbra-test-sky-XXXXXX");
    if (!mkdtemp(testdir)) {
        perror("mkdtemp");
        return 1;
    }
    test_none();
    test_determinism();
    test_catalogue();
    test_brute_force();
    test_flux_conservation();
    test_no_flicker();
    test_beam_flux();
    test_beam_brute_force();
    test_drift();
    test_colour_and_blueshift();
    test_lod();
    test_faint_exposure();
    test_starfield_errors();
    test_map_lookup();
    test_map_filtering();
    test_map_beam();
    test_map_colour();
    test_map_errors();
    test_stmap_relation();
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", testdir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", testdir);
    CHECK_DONE();
}
