/*
 * test_kerr_analytic_render.c - integrator.method analytic with spin, through the whole
 * renderer: pixel by pixel against dopri5 (the ZAMO pinhole and the distant camera, pole-on,
 * edge-on and from below, prograde and retrograde spins, with a starfield and the turbulence so
 * that the escape direction, phi and the time all reach the image), the rays the closed form
 * does not cover (|a| = 1, E <= 0 inside the ergoregion) falling back to dopri5 and counted,
 * the error estimate's reference, and integrator.method auto picking the closed form.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "physics/kerr_exact.h"
#include "render/camera.h"
#include "render/render.h"
#include "scene/scene.h"

static int load(const char *yaml, const char *const *sets, int nsets, umb_scene *sc)
{
    char err[1024];
    if (umb_scene_load_string(yaml, "test", sets, nsets, sc, err, sizeof err) != 0) {
        fprintf(stderr, "scene refused: %s\n", err);
        return -1;
    }
    return 0;
}

static int render(const char *yaml, const char *method, umb_scene *sc, umb_image *img)
{
    char set[64];
    snprintf(set, sizeof set, "integrator.method=%s", method);
    const char *sets[] = {set};
    if (load(yaml, sets, 1, sc) != 0)
        return -1;
    char err[1024];
    if (umb_render(sc, 0, img, NULL, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "render failed: %s\n", err);
        umb_scene_free(sc);
        return -1;
    }
    return 0;
}

/* |x - y| in units of float32 rounding of the larger: two doubles 1e-8 apart round to floats
 * at most one ulp (6e-8 relative) apart; "scale" covers values near 0. */
static int close_f(float x, float y, double rel, double scale)
{
    return fabs((double)x - (double)y) <= rel * fmax(fmax(fabs(x), fabs(y)), scale);
}

/* Renders yaml with analytic and with dopri5 (tolerance 1e-12: 1e-10 of the radius or better)
 * and compares every pixel's class and AOVs, and the beauty. Returns the class mismatches. */
static int compare(const char *yaml, const char *what, int *pixels)
{
    umb_scene sa, sd;
    umb_image ia, id;
    *pixels = 0;
    if (render(yaml, "analytic", &sa, &ia) != 0) {
        CHECK(0);
        return 0;
    }
    if (render(yaml, "dopri5", &sd, &id) != 0) {
        CHECK(0);
        umb_image_free(&ia);
        umb_scene_free(&sa);
        return 0;
    }
    CHECK(sa.integrator.method == UMB_METHOD_ANALYTIC);
    CHECK(ia.fallback == 0);
    CHECK(ia.unresolved == 0 && id.unresolved == 0);
    const size_t n = (size_t)ia.width * ia.height;
    *pixels = (int)n;
    int mismatch = 0, bad = 0, disk = 0, sky = 0;
    for (size_t i = 0; i < n; i++) {
        if (ia.aov[UMB_CH_HIT][i] != id.aov[UMB_CH_HIT][i]) {
            /* only a ray on the critical curve can change class: it grazes the photon shell */
            mismatch++;
            CHECK(id.aov[UMB_CH_RMIN][i] < 4.5f);
            continue;
        }
        disk += ia.aov[UMB_CH_HIT][i] == 1.0f;
        sky += ia.aov[UMB_CH_HIT][i] == 0.0f;
        int ok = ia.aov[UMB_CH_ORDER][i] == id.aov[UMB_CH_ORDER][i];
        ok &= close_f(ia.aov[UMB_CH_RHIT][i], id.aov[UMB_CH_RHIT][i], 2e-7, 1.0);
        ok &= close_f(ia.aov[UMB_CH_REDSHIFT][i], id.aov[UMB_CH_REDSHIFT][i], 2e-7, 1.0);
        ok &= close_f(ia.aov[UMB_CH_DOPPLER][i], id.aov[UMB_CH_DOPPLER][i], 2e-7, 1.0);
        ok &= close_f(ia.aov[UMB_CH_RMIN][i], id.aov[UMB_CH_RMIN][i], 2e-7, 1.0);
        ok &= close_f(ia.aov[UMB_CH_TIME][i], id.aov[UMB_CH_TIME][i], 2e-7, 100.0);
        ok &= close_f(ia.aov[UMB_CH_STMAP_R][i], id.aov[UMB_CH_STMAP_R][i], 2e-7, 1.0);
        ok &= close_f(ia.aov[UMB_CH_STMAP_G][i], id.aov[UMB_CH_STMAP_G][i], 2e-7, 1.0);
        /* the beauty: the disk's turbulence (phi, time) and the lensed stars (direction) */
        for (int k = 0; k < 4; k++)
            ok &= close_f(ia.rgba[k][i], id.rgba[k][i], 1e-5, 1e-30);
        if (!ok && bad++ < 3)
            fprintf(stderr,
                    "%s pixel %zu: rhit %.9g/%.9g g %.9g/%.9g t %.9g/%.9g rmin %.9g/%.9g "
                    "st %.9g/%.9g R %.9g/%.9g\n",
                    what, i, ia.aov[UMB_CH_RHIT][i], id.aov[UMB_CH_RHIT][i],
                    ia.aov[UMB_CH_REDSHIFT][i], id.aov[UMB_CH_REDSHIFT][i],
                    ia.aov[UMB_CH_TIME][i], id.aov[UMB_CH_TIME][i], ia.aov[UMB_CH_RMIN][i],
                    id.aov[UMB_CH_RMIN][i], ia.aov[UMB_CH_STMAP_R][i],
                    id.aov[UMB_CH_STMAP_R][i], ia.rgba[0][i], id.rgba[0][i]);
    }
    CHECK(bad == 0);
    CHECK(disk > 0); /* every view shows the disk ... */
    CHECK(sky > 0);  /* ... and the sky */
    /* the estimates: each render is compared with the other method */
    CHECK(!strcmp(ia.error.reference, "dopri5 1e-14"));
    CHECK(!strcmp(id.error.reference, "analytic"));
    CHECK(ia.error.incomplete == 0 && id.error.incomplete == 0);
    umb_image_free(&ia);
    umb_image_free(&id);
    umb_scene_free(&sa);
    umb_scene_free(&sd);
    return mismatch;
}

static const char *const cameras[2] = {"{model: pinhole, distance: 30, fov: 70",
                                       "{model: distant, screen: 30"};

static void scene_text(char *yaml, size_t len, double spin, int cam, double incl, int w, int h)
{
    snprintf(yaml, len,
             "spacetime: {spin: %g}\n"
             "camera: %s, inclination: %g}\n"
             "image: {width: %d, height: %d, samples: 1}\n"
             "disk: {outer: 14, turbulence: true}\n"
             "sky: {model: starfield, exposure: 30}\n"
             "integrator: {tolerance: 1e-12}\n"
             "output: {aovs: all}\n",
             spin, cameras[cam], incl, w, h);
}

/* Every pixel of analytic and dopri5 renders agrees. */
static void test_against_dopri5(void)
{
    const double spins[3] = {0.5, 0.998, -0.7}, incl[4] = {0.0, 60.0, 90.0, 180.0};
    int total = 0, mism = 0;
    for (int s = 0; s < 3; s++)
        for (int cam = 0; cam < 2; cam++)
            for (int j = 0; j < 4; j++) {
                char yaml[512], what[96];
                scene_text(yaml, sizeof yaml, spins[s], cam, incl[j], 32, 20);
                snprintf(what, sizeof what, "a=%g %s i=%g", spins[s], cam ? "distant" : "pinhole",
                         incl[j]);
                int n;
                const int m = compare(yaml, what, &n);
                CHECK(m <= 2); /* a pixel on the critical curve, at most */
                mism += m;
                total += n;
            }
    printf("analytic vs dopri5 1e-12: %d pixels, %d hit classes differ\n", total, mism);
}

/* The error estimate in double precision: with at most 64 pixels it re-traces every one. */
static void test_estimate_double(void)
{
    const double spins[3] = {0.5, 0.998, -0.7};
    for (int s = 0; s < 3; s++)
        for (int cam = 0; cam < 2; cam++) {
            char yaml[512];
            scene_text(yaml, sizeof yaml, spins[s], cam, 75.0, 8, 8);
            umb_scene sc;
            umb_image img;
            if (render(yaml, "analytic", &sc, &img) != 0) {
                CHECK(0);
                continue;
            }
            const umb_error_estimate *e = &img.error;
            CHECK(e->pixels == 64);
            CHECK(!strcmp(e->reference, "dopri5 1e-14"));
            CHECK(e->class_mismatch == 0 && e->incomplete == 0);
            /* ~1e-8 relative: r and g of order 1-20, the time ~1000 M */
            CHECK(e->max[UMB_CH_RHIT] >= 0.0 && e->max[UMB_CH_RHIT] < 1e-8 * 20);
            CHECK(e->max[UMB_CH_REDSHIFT] < 1e-8);
            CHECK(e->max[UMB_CH_DOPPLER] < 1e-8);
            CHECK(e->max[UMB_CH_RMIN] < 1e-8 * 30);
            CHECK(e->max[UMB_CH_TIME] < 1e-8 * 1000);
            CHECK(e->max[UMB_CH_STMAP_R] < 1e-8 && e->max[UMB_CH_STMAP_G] < 1e-8);
            CHECK(e->max[UMB_CH_ORDER] == 0.0);
            if (e->max[UMB_CH_RHIT] >= 2e-7 || e->max[UMB_CH_TIME] >= 1e-5)
                fprintf(stderr, "a=%g cam %d: rhit %.2e time %.2e\n", spins[s], cam,
                        e->max[UMB_CH_RHIT], e->max[UMB_CH_TIME]);
            umb_image_free(&img);
            umb_scene_free(&sc);
        }
}

/* Pixels the closed form does not cover: traced by dopri5, counted, identical to dopri5's. */
static void check_fallback(const char *yaml, int all)
{
    umb_scene sa, sd;
    umb_image ia, id;
    if (render(yaml, "analytic", &sa, &ia) != 0 || render(yaml, "dopri5", &sd, &id) != 0) {
        CHECK(0);
        return;
    }
    umb_camera cam;
    umb_camera_init(&cam, &sa);
    long long refused = 0;
    int same = 1;
    for (int y = 0; y < ia.height; y++)
        for (int x = 0; x < ia.width; x++) {
            umb_camera_ray cr;
            umb_kx_orbit o;
            umb_camera_generate(&cam, x + 0.5, y + 0.5, &cr);
            if (umb_kx_orbit_init(&o, &cr.geo.kerr, 0) == 0)
                continue;
            refused++;
            const size_t i = (size_t)y * ia.width + x;
            for (int k = 0; k < UMB_CH_COUNT; k++)
                if (ia.aov[k] && memcmp(&ia.aov[k][i], &id.aov[k][i], sizeof(float)))
                    same = 0;
            for (int k = 0; k < 4; k++)
                if (memcmp(&ia.rgba[k][i], &id.rgba[k][i], sizeof(float)))
                    same = 0;
        }
    printf("fallback: %lld of %lld rays (%lld refused pixels)\n", ia.fallback, ia.rays, refused);
    CHECK(ia.fallback > 0);
    CHECK(ia.fallback == refused); /* one sample a pixel: the centre ray is the beauty's */
    CHECK(!all || ia.fallback == ia.rays);
    CHECK(all || ia.fallback < ia.rays);
    CHECK(same);
    CHECK(id.fallback == 0);
    /* the analytic render's estimate is against dopri5; the dopri5 render's against the
     * closed form where it applies and dopri5 at 1e-13 elsewhere */
    CHECK(!strcmp(ia.error.reference, "dopri5 1e-13"));
    printf("dopri5 render's reference: %s\n", id.error.reference);
    CHECK(!strcmp(id.error.reference, all ? "dopri5 1e-13" : "analytic+dopri5 1e-13"));
    umb_image_free(&ia);
    umb_image_free(&id);
    umb_scene_free(&sa);
    umb_scene_free(&sd);
}

static void test_fallback(void)
{
    /* |a| = 1: no closed form (r+ = r-) */
    check_fallback("spacetime: {spin: 1}\n"
                   "camera: {model: pinhole, distance: 20, fov: 50, inclination: 70}\n"
                   "image: {width: 16, height: 10, samples: 1}\n"
                   "output: {aovs: all}\n",
                   1);
    /* a ZAMO inside the ergoregion (r_ergo = 1.94 at 70 degrees): rays of E <= 0 */
    check_fallback("spacetime: {spin: 0.998}\n"
                   "camera: {model: pinhole, distance: 1.8, fov: 120, inclination: 70}\n"
                   "image: {width: 24, height: 16, samples: 1}\n"
                   "disk: {outer: 14}\n"
                   "output: {aovs: all}\n",
                   0);
}

/* The dopri5 render's estimate is against the closed form, whatever the spin. */
static void test_estimate_reference(void)
{
    const char *yaml = "spacetime: {spin: 0.9}\n"
                       "camera: {model: pinhole, distance: 30, fov: 40, inclination: 80}\n"
                       "image: {width: 12, height: 8, samples: 1}\n"
                       "disk: {outer: 14}\n"
                       "output: {aovs: all}\n";
    umb_scene sc;
    umb_image img;
    if (render(yaml, "dopri5", &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    CHECK(!strcmp(img.error.reference, "analytic"));
    CHECK(img.error.class_mismatch == 0);
    /* dopri5 at its default 1e-11 against the exact radius */
    CHECK(img.error.max[UMB_CH_RHIT] > 0.0 && img.error.max[UMB_CH_RHIT] < 1e-6);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

/* integrator.method's default, auto: the closed form, but dopri5 with a soft disk. */
static void test_auto(void)
{
    umb_scene sc;
    const char *spin = "spacetime: {spin: 0.9}\n";
    if (load(spin, NULL, 0, &sc) == 0) {
        CHECK(sc.integrator.method == UMB_METHOD_ANALYTIC);
        umb_scene_free(&sc);
    } else
        CHECK(0);
    if (load("", NULL, 0, &sc) == 0) {
        CHECK(sc.integrator.method == UMB_METHOD_ANALYTIC);
        umb_scene_free(&sc);
    } else
        CHECK(0);
    const char *soft[] = {"disk.thickness=0.2"};
    if (load(spin, soft, 1, &sc) == 0) {
        CHECK(sc.integrator.method == UMB_METHOD_DOPRI5);
        umb_scene_free(&sc);
    } else
        CHECK(0);
    const char *off[] = {"disk.thickness=0.2", "disk.enabled=false"};
    if (load(spin, off, 2, &sc) == 0) { /* no disk: nothing soft to integrate */
        CHECK(sc.integrator.method == UMB_METHOD_ANALYTIC);
        umb_scene_free(&sc);
    } else
        CHECK(0);
    const char *explicit[] = {"integrator.method=dopri5"};
    if (load(spin, explicit, 1, &sc) == 0) {
        CHECK(sc.integrator.method == UMB_METHOD_DOPRI5);
        umb_scene_free(&sc);
    } else
        CHECK(0);
    char err[512];
    const char *soft_an[] = {"disk.thickness=0.2", "integrator.method=analytic"};
    CHECK(umb_scene_load_string(spin, "x.yaml", soft_an, 2, &sc, err, sizeof err) != 0);
    CHECK(strstr(err, "integrator.method: analytic cannot integrate a soft disk") != NULL);
    const char *rk4[] = {"integrator.method=rk4"};
    CHECK(umb_scene_load_string(spin, "x.yaml", rk4, 1, &sc, err, sizeof err) != 0);
    CHECK(strstr(err, "rk4 works for spin 0 only (allowed with spin 0.9: dopri5, analytic or "
                      "auto)") != NULL);
    /* the default scene with spin renders with the closed form */
    umb_image img;
    if (load("spacetime: {spin: 0.9}\nimage: {width: 16, height: 9}\n", NULL, 0, &sc) == 0) {
        if (umb_render(&sc, 0, &img, NULL, NULL, err, sizeof err) == 0) {
            CHECK(img.fallback == 0);
            CHECK(img.drift_max == 0.0); /* the closed form has no drift; dopri5 always some */
            umb_image_free(&img);
        } else
            CHECK(0);
        umb_scene_free(&sc);
    } else
        CHECK(0);
}

int main(void)
{
    test_auto();
    test_estimate_reference();
    test_fallback();
    test_estimate_double();
    test_against_dopri5();
    CHECK_DONE();
}
