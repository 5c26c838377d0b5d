/*
 * test_kerr_render.c - Kerr through the whole renderer: the shadow's width measured on the image
 * against Bardeen's critical curve, and extreme spins and cameras rendered without NaN, without
 * unresolved rays and with bounded work.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "check.h"
#include "physics/constants.h"
#include "physics/kerr.h"
#include "render/render.h"
#include "scene/scene.h"

static int render(const char *yaml, umb_scene *sc, umb_image *img)
{
    char err[1024];
    if (umb_scene_load_string(yaml, "test", NULL, 0, sc, err, sizeof err) != 0) {
        fprintf(stderr, "scene refused: %s\n", err);
        return -1;
    }
    if (umb_render(sc, 0, img, NULL, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "render failed: %s\n", err);
        umb_scene_free(sc);
        return -1;
    }
    return 0;
}

/* Extremes of alpha on the critical curve: its ends, where beta = 0 (Bardeen 1973). */
static void critical_alpha_range(double a, double theta_o, double *lo, double *hi)
{
    double r_lo, r_hi;
    umb_kerr_photon_orbits(a, &r_lo, &r_hi);
    *lo = INFINITY, *hi = -INFINITY;
    const int n = 200000;
    for (int i = 0; i <= n; i++) {
        const double r = r_lo + (r_hi - r_lo) * i / n;
        double al, be;
        if (umb_kerr_critical_screen(a, theta_o, r, &al, &be) == 0) {
            *lo = fmin(*lo, al);
            *hi = fmax(*hi, al);
        }
    }
}

/* One image row through beta = 0 of a distant camera, no disk: the captured run of pixels is
 * the shadow's horizontal diameter, which must match the critical curve to a pixel. */
static void test_shadow_width(void)
{
    const double spins[3] = {0.5, 0.9, 0.998}, incl[3] = {17.0, 60.0, 90.0};
    const int W = 1601;
    const double screen = 16.0, px = screen / W;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            char yaml[512];
            snprintf(yaml, sizeof yaml,
                     "spacetime: {spin: %g}\n"
                     "camera: {model: distant, screen: %g, inclination: %g}\n"
                     "image: {width: %d, height: 1}\n"
                     "disk: {enabled: false}\n"
                     "integrator: {tolerance: 1e-10}\n"
                     "output: {aovs: [hit, impact]}\n",
                     spins[i], screen, incl[j], W);
            umb_scene sc;
            umb_image img;
            if (render(yaml, &sc, &img) != 0) {
                CHECK(0);
                continue;
            }
            double lo = INFINITY, hi = -INFINITY;
            for (int x = 0; x < W; x++)
                if (img.aov[UMB_CH_HIT][x] == 2.0f) {
                    lo = fmin(lo, img.aov[UMB_CH_IMPACT_X][x]);
                    hi = fmax(hi, img.aov[UMB_CH_IMPACT_X][x]);
                }
            double want_lo, want_hi;
            critical_alpha_range(spins[i], incl[j] * UMB_PI / 180.0, &want_lo, &want_hi);
            /* the captured run ends within one pixel inside the curve */
            CHECK_NEAR(lo, want_lo, px);
            CHECK_NEAR(hi, want_hi, px);
            CHECK(img.unresolved == 0);
            umb_image_free(&img);
            umb_scene_free(&sc);
        }
    /* The notes' value: a = 0.9 seen at 60 degrees spans alpha in [-3.0959, 6.5894]. */
    double lo, hi;
    critical_alpha_range(0.9, 60.0 * UMB_PI / 180.0, &lo, &hi);
    CHECK_NEAR(lo, -3.0959, 1e-4);
    CHECK_NEAR(hi, 6.5894, 1e-4);
}

/* Every buffer finite, no unresolved ray, bounded steps. */
static void check_sane(const umb_image *img, const char *what)
{
    const size_t n = (size_t)img->width * img->height;
    long bad = 0;
    for (int k = 0; k < 4; k++)
        for (size_t i = 0; i < n; i++)
            bad += !isfinite(img->rgba[k][i]);
    for (int k = 0; k < UMB_CH_COUNT; k++)
        if (img->aov[k])
            for (size_t i = 0; i < n; i++)
                bad += !isfinite(img->aov[k][i]);
    if (bad || img->unresolved || img->steps > 5000LL * img->rays)
        fprintf(stderr, "%s: %ld non-finite, %lld unresolved, %.1f steps/ray\n", what, bad,
                img->unresolved, (double)img->steps / img->rays);
    CHECK(bad == 0);
    CHECK(img->unresolved == 0);
    CHECK(img->steps <= 5000LL * img->rays);
}

static void test_extremes(void)
{
    static const char *const cases[] = {
        "spacetime: {spin: 1e-9}\ncamera: {inclination: 70}\n",
        "spacetime: {spin: 0.9999}\ncamera: {inclination: 80}\n",
        "spacetime: {spin: 1}\ncamera: {inclination: 80}\n",
        "spacetime: {spin: -0.998}\ncamera: {inclination: 60}\n",
        /* pole-on: every ray has L_z = 0 and those that wind cross the axis */
        "spacetime: {spin: 0.9}\ncamera: {inclination: 0}\n",
        "spacetime: {spin: 0.9}\ncamera: {inclination: 180}\n",
        /* edge-on */
        "spacetime: {spin: 0.9}\ncamera: {inclination: 90}\n",
        /* a ZAMO camera at 1.1 r+, inside the ergoregion (r+ = 1.4359 at a = 0.9) */
        "spacetime: {spin: 0.9}\ncamera: {distance: 1.5795, fov: 120, inclination: 70}\n"
        "disk: {outer: 10}\n",
        "spacetime: {spin: 0.9}\ncamera: {model: distant, screen: 24, inclination: 1e-6}\n",
        "spacetime: {spin: 0.5}\ndisk: {inner: 1.8661, outer: 1e4}\n",
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char yaml[768];
        snprintf(yaml, sizeof yaml, "%simage: {width: 48, height: 27, samples: 2}\n"
                                    "integrator: {tolerance: 1e-9}\n", cases[k]);
        umb_scene sc;
        umb_image img;
        if (render(yaml, &sc, &img) != 0) {
            CHECK(0);
            continue;
        }
        check_sane(&img, cases[k]);
        /* the render's own error estimate agrees on the class of every sampled pixel */
        CHECK(img.error.pixels > 0 && img.error.class_mismatch <= 1);
        umb_image_free(&img);
        umb_scene_free(&sc);
    }
}

static void test_spin_zero_path(void)
{
    /* spin 0 keeps the Schwarzschild path: the same scene with rk4 is accepted at a = 0 and
     * refused with spin, and an a = 1e-9 render matches a = 0 to the integrators' accuracy. */
    umb_scene sc;
    char err[512];
    CHECK(umb_scene_load_string("integrator: {method: rk4}\n", "t", NULL, 0, &sc, err,
                                sizeof err) == 0);
    umb_scene_free(&sc);
    CHECK(umb_scene_load_string("spacetime: {spin: 0.3}\nintegrator: {method: rk4}\n", "t", NULL,
                                0, &sc, err, sizeof err) != 0);
    umb_image i0, i1;
    umb_scene s0, s1;
    const char *base = "camera: {model: distant, screen: 30, inclination: 70}\n"
                       "image: {width: 40, height: 24}\nintegrator: {tolerance: 1e-11}\n";
    char with_spin[512];
    snprintf(with_spin, sizeof with_spin, "spacetime: {spin: 1e-9}\n%s", base);
    if (render(base, &s0, &i0) != 0 || render(with_spin, &s1, &i1) != 0) {
        CHECK(0);
        return;
    }
    int wrong = 0;
    double dr = 0.0, dg = 0.0;
    for (int i = 0; i < 40 * 24; i++) {
        wrong += i0.aov[UMB_CH_HIT][i] != i1.aov[UMB_CH_HIT][i];
        dr = fmax(dr, fabs(i0.aov[UMB_CH_RHIT][i] - i1.aov[UMB_CH_RHIT][i]));
        dg = fmax(dg, fabs(i0.aov[UMB_CH_REDSHIFT][i] - i1.aov[UMB_CH_REDSHIFT][i]));
    }
    CHECK(wrong == 0);
    CHECK(dr < 1e-5);
    CHECK(dg < 1e-6);
    umb_image_free(&i0);
    umb_image_free(&i1);
    umb_scene_free(&s0);
    umb_scene_free(&s1);
}

static void test_kerr_hit_azimuth(void)
{
    /* Distant observer at 60 deg, alpha = 10, beta = 0: at a -> 0 the hit is at azimuth pi/2
     * (the Schwarzschild orbit plane is spanned by e_r and e_phi); with spin it moves, but at
     * r ~ 10 M by much less than a radian. */
    umb_kerr_ray k;
    umb_trace_opts o = {UMB_INTEGRATOR_DOPRI5, 1e-11, 0.0, 1000000, 1, 2.0, 100.0, 0, 0.0, 0};
    umb_trace_result r0, r9;
    umb_kerr_ray_distant(1e-9, 60.0 * UMB_PI / 180.0, 10.0, 0.0, &k);
    umb_kerr_trace(&k, &o, &r0, NULL);
    umb_kerr_ray_distant(0.9, 60.0 * UMB_PI / 180.0, 10.0, 0.0, &k);
    umb_kerr_trace(&k, &o, &r9, NULL);
    CHECK(r0.hit == UMB_HIT_DISK && r9.hit == UMB_HIT_DISK);
    CHECK_NEAR(r0.hit_azimuth, 0.5 * UMB_PI, 1e-7);
    CHECK(fabs(r9.hit_azimuth - 0.5 * UMB_PI) < 0.5 && r9.hit_azimuth != r0.hit_azimuth);
}

/* The sky's footprints on the Kerr path (render.c, add_sky): the same bits for 1 and 2
 * threads, the fit for N = 2 completed by one Kerr ray per pixel, and a = 1e-9 drawing the
 * starfield as a = 0 does (the Kerr tracer and the Schwarzschild one agree on directions and
 * so on beams). */
static void test_kerr_sky_footprint(void)
{
    const char *yaml = "camera: {model: pinhole, distance: 30, fov: 50, inclination: 70}\n"
                       "image: {width: 48, height: 27}\n"
                       "sky: {model: starfield, density: 2e4, exposure: 45}\n"
                       "output: {aovs: []}\nintegrator: {tolerance: 1e-11}\n";
    const char *spins[] = {"spacetime.spin=0.9", "spacetime.spin=1e-9", "spacetime.spin=0"};
    umb_image tiny[2];
    for (int q = 0; q < 2; q++) {
        const int N = q == 0 ? 2 : 3;
        char ns[32];
        snprintf(ns, sizeof ns, "image.samples=%d", N);
        for (int sp = 0; sp < 3; sp++) {
            if (sp == 2 && N == 2)
                continue;
            const char *sets[2] = {spins[sp], ns};
            umb_scene sc;
            char err[512];
            if (umb_scene_load_string(yaml, "t", sets, 2, &sc, err, sizeof err) != 0) {
                fprintf(stderr, "%s\n", err);
                CHECK(0);
                return;
            }
            umb_image a, b;
            CHECK(umb_render(&sc, 1, &a, NULL, NULL, err, sizeof err) == 0);
            if (sp == 0) {
                CHECK(umb_render(&sc, 2, &b, NULL, NULL, err, sizeof err) == 0);
                int same = 1;
                for (int k = 0; k < 4; k++)
                    for (int i = 0; i < 48 * 27; i++)
                        same &= a.rgba[k][i] == b.rgba[k][i];
                CHECK(same);
                CHECK(a.sky_beams[0] > a.sky_beams[1] && a.sky_beams[0] > 50);
                if (N == 2) /* one completing ray per pixel whose two samples escaped */
                    CHECK(a.sky_beam_rays >= a.sky_beams[0] / 2);
                umb_image_free(&b);
            }
            if (N == 3 && sp >= 1)
                tiny[sp - 1] = a;
            else
                umb_image_free(&a);
            umb_scene_free(&sc);
        }
    }
    double peak = 0.0, worst = 0.0;
    for (int i = 0; i < 48 * 27; i++)
        peak = fmax(peak, tiny[1].rgba[1][i]);
    for (int i = 0; i < 48 * 27; i++)
        worst = fmax(worst, fabs(tiny[0].rgba[1][i] - tiny[1].rgba[1][i]) / peak);
    printf("starfield at a = 1e-9 (Kerr path) against a = 0: largest difference %.1e of the "
           "peak\n", worst);
    CHECK(peak > 0.0);
    CHECK_NEAR(worst, 0.0, 1e-4);
    umb_image_free(&tiny[0]);
    umb_image_free(&tiny[1]);
}

int main(void)
{
    test_kerr_sky_footprint();
    test_kerr_hit_azimuth();
    test_shadow_width();
    test_extremes();
    test_spin_zero_path();
    CHECK_DONE();
}
