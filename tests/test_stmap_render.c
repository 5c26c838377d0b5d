/*
 * test_stmap_render.c - the starfield and the map are sampled where stmap says.
 *
 * Whole renders (umb_render, as umbra-render runs it) of a small pinhole scene with
 * image.samples 1, so that each pixel's beauty ray is its stmap ray, checked against what a
 * compositor does with the stmap.R/G channels, using only what docs/sky.md promises:
 *
 *   map:       on sky pixels the beauty, divided by the camera's blueshift nu^4 =
 *              (1 - 2/r)^-2 and the exposure 2^(output.exposure + sky.exposure), must be a
 *              smooth analytic world map (bilinear at texel centres) along the direction the
 *              plate's inverse formula gives (stmap.R, stmap.G), the map turned by
 *              sky.rotation + drift time. And the compositor's path: the world map resampled
 *              into the view-centred plate (each texel = the map along the texel's direction),
 *              looked up bilinearly at each pixel's stmap as an STMap node does, must match the
 *              beauty to the error of that double resampling.
 *   starfield: the sky module evaluated along the direction each pixel's stmap names (the
 *              plate's inverse), at the pixel's unlensed footprint, must be the beauty; and
 *              the brightest sky pixel must look at a catalogue star.
 *
 * The map and scenes are written into a fresh directory under the build tree, removed at the end.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "io/exr.h"
#include "physics/constants.h"
#include "render/aov.h"
#include "render/render.h"
#include "render/sky.h"
#include "scene/scene.h"

#ifndef UMBRA_BINARY_DIR
#define UMBRA_BINARY_DIR "/tmp"
#endif

#define TWO_PI (2.0 * UMB_PI)
#define DEG (UMB_PI / 180.0)

/* The scene: a static pinhole at 30 M, 70 degrees from the spin axis, a 60-degree view wide
 * enough for sky seen straight, lensed around the shadow and bent behind the camera. */
enum { W = 128, H = 80 };
/* The world map and the view-centred plate made from it. */
enum { MAP_W = 512, MAP_H = 256, PLATE_W = 1024, PLATE_H = 512 };
static const double R_CAM = 30.0, INCL = 70.0, FOV = 60.0;

static char testdir[512];

/* ---- the documented frames (docs/sky.md) ---- */

/* World map coordinates -> direction: lon = 2 pi (1/2 - s), lat = pi (v - 1/2). */
static void world_dir(double s, double v, double d[3])
{
    const double lon = TWO_PI * (0.5 - s), lat = UMB_PI * (v - 0.5);
    d[0] = cos(lat) * cos(lon), d[1] = cos(lat) * sin(lon), d[2] = sin(lat);
}

/* Direction -> world map coordinates of the map turned by `turn` radians about +z:
 * s = 1/2 - (lon - turn) / 2 pi (mod 1), v = 1/2 + lat / pi. */
static void world_coords(const double d[3], double turn, double *s, double *v)
{
    double sv = 0.5 - (atan2(d[1], d[0]) - turn) / TWO_PI;
    *s = sv - floor(sv);
    *v = 0.5 + atan2(d[2], hypot(d[0], d[1])) / UMB_PI;
}

/* The view-centred plate's inverse: plate (u, v) -> direction, for a camera at inclination
 * theta_o (e_r, e_theta, e_phi the camera's frame at azimuth 0). */
static void plate_dir(double theta_o, double u, double v, double d[3])
{
    const double er[3] = {sin(theta_o), 0.0, cos(theta_o)};
    const double eth[3] = {cos(theta_o), 0.0, -sin(theta_o)};
    const double eph[3] = {0.0, 1.0, 0.0};
    const double lon = TWO_PI * (u - 0.5), lat = UMB_PI * (v - 0.5);
    for (int k = 0; k < 3; k++)
        d[k] = cos(lat) * cos(lon) * -er[k] + cos(lat) * sin(lon) * eph[k] +
               sin(lat) * -eth[k];
}

/* ---- lat-long images ---- */

typedef struct {
    int w, h;
    float *rgb[3];          /* planes, row 0 = top (v = 1) */
} latlong;

static int latlong_alloc(latlong *im, int w, int h)
{
    im->w = w, im->h = h;
    int fail = 0;
    for (int c = 0; c < 3; c++)
        fail |= !(im->rgb[c] = malloc(sizeof(float) * (size_t)w * h));
    return fail ? -1 : 0;
}

static void latlong_free(latlong *im)
{
    for (int c = 0; c < 3; c++)
        free(im->rgb[c]);
}

/* Bilinear at texel centres ((i + 1/2)/w, 1 - (j + 1/2)/h), periodic in s, clamped in v: the
 * lookup of an STMap with a bilinear filter (oiiotool --st_warp:filter=triangle) and of a plain
 * lat-long resampler. */
static void latlong_bilinear(const latlong *im, double s, double v, double out[3])
{
    const double x = s * im->w - 0.5, y = (1.0 - v) * im->h - 0.5;
    const double xf = floor(x);
    const double fx = x - xf;
    int i0 = (int)xf % im->w;
    if (i0 < 0)
        i0 += im->w;
    const int i1 = (i0 + 1) % im->w;
    const double yc = fmin(fmax(y, 0.0), im->h - 1.0);
    int j0 = (int)yc;
    if (j0 > im->h - 2)
        j0 = im->h - 2;
    const double fy = yc - j0;
    const size_t a = (size_t)j0 * im->w, b = a + im->w;
    for (int c = 0; c < 3; c++) {
        const float *p = im->rgb[c];
        out[c] = (1 - fy) * ((1 - fx) * p[a + i0] + fx * p[a + i1]) +
                 fy * ((1 - fx) * p[b + i0] + fx * p[b + i1]);
    }
}

/* A smooth test sky: low-order polynomials of the direction (so smooth everywhere on the
 * sphere, poles and seam included) with a sixfold azimuthal wave, Re (x + iy)^6, whose slopes
 * (up to ~2 per radian) make a misplaced lookup show. Positive, about 0.3 .. 2. */
static void pattern(const double d[3], double rgb[3])
{
    const double x = d[0], y = d[1], z = d[2];
    const double re6 = pow(x, 6) - 15 * pow(x, 4) * y * y + 15 * x * x * pow(y, 4) - pow(y, 6);
    rgb[0] = 1.0 + 0.4 * x + 0.3 * re6;
    rgb[1] = 1.0 + 0.4 * y - 0.3 * re6 + 0.2 * z;
    rgb[2] = 1.0 + 0.5 * z + 0.3 * (x * x - y * y);
}

/* The world map: the pattern at each texel centre, written as an EXR (no chromaticities, so
 * taken as ACEScg as it is). */
static int write_world_map(const char *path, latlong *map)
{
    if (latlong_alloc(map, MAP_W, MAP_H))
        return -1;
    for (int j = 0; j < map->h; j++)
        for (int i = 0; i < map->w; i++) {
            double d[3], rgb[3];
            world_dir((i + 0.5) / map->w, 1.0 - (j + 0.5) / map->h, d);
            pattern(d, rgb);
            for (int c = 0; c < 3; c++)
                map->rgb[c][(size_t)j * map->w + i] = (float)rgb[c];
        }
    const char *names[3] = {"R", "G", "B"};
    umb_exr_channel ch[3];
    for (int c = 0; c < 3; c++)
        ch[c] = (umb_exr_channel){.name = names[c], .data = map->rgb[c], .type = UMB_EXR_FLOAT};
    const umb_exr_part part = {.width = map->w, .height = map->h, .channels = ch, .nchannels = 3};
    char err[512];
    if (umb_exr_write(path, &part, 1, UMB_EXR_ZIP, err, sizeof err) != 0) {
        fprintf(stderr, "write %s: %s\n", path, err);
        return -1;
    }
    return 0;
}

/* The plate a compositor makes from the world map: each plate texel is the map along the
 * texel's direction (the plate's inverse), the map turned by `turn` about +z. */
static int make_plate(const latlong *map, double turn, int pw, int ph, latlong *plate)
{
    if (latlong_alloc(plate, pw, ph))
        return -1;
    for (int j = 0; j < ph; j++)
        for (int i = 0; i < pw; i++) {
            double d[3], s, v, rgb[3];
            plate_dir(INCL * DEG, (i + 0.5) / pw, 1.0 - (j + 0.5) / ph, d);
            world_coords(d, turn, &s, &v);
            latlong_bilinear(map, s, v, rgb);
            for (int c = 0; c < 3; c++)
                plate->rgb[c][(size_t)j * pw + i] = (float)rgb[c];
        }
    return 0;
}

static int render_text(const char *yaml, umb_scene *sc, umb_image *img)
{
    char err[1024];
    if (umb_scene_load_string(yaml, "test", NULL, 0, sc, err, sizeof err) != 0) {
        fprintf(stderr, "scene refused: %s\n", err);
        return -1;
    }
    if (umb_render(sc, 2, img, NULL, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "render failed: %s\n", err);
        umb_scene_free(sc);
        return -1;
    }
    return 0;
}

/* The static camera's blueshift of light from infinity, 1/sqrt(1 - 2/r) (docs/sky.md). */
static double camera_nu(void)
{
    return 1.0 / sqrt(1.0 - 2.0 / R_CAM);
}

/* ---- the map ---- */

/* Worst relative difference, over sky pixels away from the poles, between the beauty (with
 * the blueshift and exposure taken out) and a lookup at each pixel's stmap: the plate
 * STMapped at (stmap.R + du, stmap.G), or with plate = NULL the world map itself along the
 * direction the stmap names. *used counts the pixels compared, *bent those of them that see
 * the sky more than 60 degrees from the view axis -e_r: with a 60-degree view, only light
 * bent around the hole does. */
static double map_mismatch(const umb_image *img, const latlong *map, const latlong *plate,
                           double turn, double scale, double du, int *used, int *bent)
{
    const double er[3] = {sin(INCL * DEG), 0.0, cos(INCL * DEG)};
    const float *st_u = img->aov[UMB_CH_STMAP_R], *st_v = img->aov[UMB_CH_STMAP_G];
    const float *hit = img->aov[UMB_CH_HIT];
    double worst = 0.0;
    *used = *bent = 0;
    for (int i = 0; i < W * H; i++) {
        if (hit[i] != 0.0f)
            continue;
        const double u = st_u[i], v = st_v[i];
        double d[3], s, vm;
        plate_dir(INCL * DEG, u, v, d);
        world_coords(d, turn, &s, &vm);
        /* Away from the world map's poles (|lat| > 50 degrees: the renderer spreads its taps
         * along the narrowing rows there, and blends toward the pole value within half a
         * texel) and from the plate's top and bottom texel rows (clamped). */
        if (fabs(vm - 0.5) > 50.0 / 180.0 || fabs(v - 0.5) > 0.5 - 1.0 / PLATE_H)
            continue;
        double want[3];
        if (plate)
            latlong_bilinear(plate, u + du, v, want);
        else
            latlong_bilinear(map, s, vm, want);
        for (int c = 0; c < 3; c++)
            worst = fmax(worst, fabs(img->rgba[c][i] / scale - want[c]) / want[c]);
        (*used)++;
        *bent += -(d[0] * er[0] + d[1] * er[1] + d[2] * er[2]) < cos(60.0 * DEG);
    }
    return worst;
}

static void test_map(void)
{
    char map_path[600], yaml[2048];
    snprintf(map_path, sizeof map_path, "%s/world.exr", testdir);
    latlong map;
    if (write_world_map(map_path, &map)) {
        CHECK(0);
        return;
    }
    /* sky.rotation 40 degrees and a drift of 0.01 rad/s at t = 5 s: the plate must be the
     * world map turned by both. */
    const double rotation = 40.0, drift = 0.01, time = 5.0, out_exp = -0.5, sky_exp = 1.5;
    snprintf(yaml, sizeof yaml,
             "camera: {model: pinhole, distance: %g, fov: %g, inclination: %g}\n"
             "image: {width: %d, height: %d, samples: 1}\n"
             "disk: {outer: 14}\n"
             "sky: {model: map, map: '%s', rotation: %g, drift: %g, exposure: %g}\n"
             "animation: {time: %g}\n"
             "output: {exposure: %g, aovs: [stmap, hit]}\n",
             R_CAM, FOV, INCL, W, H, map_path, rotation, drift, sky_exp, time, out_exp);
    umb_scene sc;
    umb_image img;
    if (render_text(yaml, &sc, &img) != 0) {
        CHECK(0);
        latlong_free(&map);
        return;
    }
    const double turn = rotation * DEG + drift * time;
    const double scale = pow(camera_nu(), 4) * pow(2.0, out_exp + sky_exp);
    int used, bent, n_other, bent_other;
    /* 1. The renderer looked the map up where stmap says: the beauty is the world map, bilinear
     * at texel centres, along the direction of the plate's inverse of (stmap.R, stmap.G).
     * Tolerance: the float32 beauty (6e-8) and the float32 stmap, which fixes the direction to
     * ~2 pi 2^-24 = 4e-7 rad, times the map's slopes (<~ 2.5 per rad): ~1e-6 relative. */
    const double direct = map_mismatch(&img, &map, NULL, turn, scale, 0.0, &used, &bent);
    printf("map: %d sky pixels (%d bent by more than 60 degrees); beauty / (nu^4 2^E) vs the "
           "world map at stmap's direction: worst relative difference %.2e\n", used, bent,
           direct);
    CHECK(used > 2000);
    CHECK(bent > 100); /* the sky lensed around the hole is compared, not only the sky ahead */
    CHECK_NEAR(direct, 0.0, 3e-6);
    /* Without the camera's blueshift the sky would be 1/nu^4 = 13 % too dark. */
    CHECK(map_mismatch(&img, &map, NULL, turn, pow(2.0, out_exp + sky_exp), 0.0, &n_other,
                       &bent_other) > 0.1);

    /* 2. The compositor's path: the plate made from the world map, STMapped. */
    latlong plate;
    if (make_plate(&map, turn, PLATE_W, PLATE_H, &plate) == 0) {
        const double worst = map_mismatch(&img, &map, &plate, turn, scale, 0.0, &n_other,
                                         &bent_other);
        /* Tolerance: the plate is a second bilinear resampling of the bilinear world map, whose
         * slope jumps by ~h_w |f''| at the map's texel edges; the plate's bilinear misses a
         * kink by up to ~(h_p / 4) of the jump: (h_p h_w / 4) |f''| = 2.1e-4 with
         * h_p = 2 pi / 1024, h_w = 2 pi / 512 and |f''| <~ 11 (the sixfold wave), 7e-4 of the
         * smallest value 0.3. A plate half a texel off (the texel-centre convention's worth)
         * costs |f'| h_p / 2, ~10x more, and is checked to fail. */
        const double tol = 1e-3;
        printf("map: the plate STMapped vs the beauty: worst relative difference %.2e "
               "(tolerance %.0e)\n", worst, tol);
        CHECK_NEAR(worst, 0.0, tol);
        const double slipped = map_mismatch(&img, &map, &plate, turn, scale, 0.5 / PLATE_W,
                                            &n_other, &bent_other);
        printf("map: the plate half a texel off: %.2e\n", slipped);
        CHECK(slipped > 5.0 * tol);
        latlong_free(&plate);
    } else {
        CHECK(0);
    }
    umb_image_free(&img);
    umb_scene_free(&sc);
    latlong_free(&map);
}

/* ---- the starfield ---- */

static void test_starfield(void)
{
    const unsigned seed = 11;
    const double density = 200.0, sky_exp = 25.0, drift = 0.05, time = 4.0;
    char yaml[2048];
    snprintf(yaml, sizeof yaml,
             "camera: {model: pinhole, distance: %g, fov: %g, inclination: %g}\n"
             "image: {width: %d, height: %d, samples: 1}\n"
             "disk: {outer: 14}\n"
             "sky: {model: starfield, seed: %u, density: %g, exposure: %g, drift: %g}\n"
             "animation: {time: %g}\n"
             "output: {exposure: 0, aovs: [stmap, hit]}\n",
             R_CAM, FOV, INCL, W, H, seed, density, sky_exp, drift, time);
    umb_scene sc;
    umb_image img;
    if (render_text(yaml, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_STARFIELD;
    p.seed = seed, p.density = density, p.exposure = sky_exp, p.drift = drift;
    umb_sky sky;
    char err[512];
    if (umb_sky_init(&sky, &p, err, sizeof err) != 0) {
        fprintf(stderr, "sky: %s\n", err);
        CHECK(0);
        umb_image_free(&img);
        umb_scene_free(&sc);
        return;
    }
    /* The renderer's footprint for one sample: the pixel's unlensed beam, angular radius
     * (pixel size) / sqrt(pi), pixel size 2 tan(fov/2) / width (docs/sky.md). */
    const double fp = 2.0 * tan(0.5 * FOV * DEG) / W / sqrt(UMB_PI);
    const double nu = camera_nu();
    /* The faint limit's peak, for an absolute floor of the tolerance. */
    const double faint_peak = pow(2.0, sky_exp - umb_sky_faint_exposure(&sky, fp, 0.0));
    const float *st_u = img.aov[UMB_CH_STMAP_R], *st_v = img.aov[UMB_CH_STMAP_G];
    const float *hit = img.aov[UMB_CH_HIT];
    double worst = 0.0, brightest = 0.0, bright_dir[3] = {0, 0, 1};
    int used = 0, stars = 0, off_by_one = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x + 1 < W; x++) { /* the last column has no right neighbour */
            const int i = y * W + x;
            if (hit[i] != 0.0f)
                continue;
            double d[3], rgb[3];
            plate_dir(INCL * DEG, st_u[i], st_v[i], d);
            umb_sky_rgb(&sky, d, time, fp, 0.0, nu, rgb);
            /* Tolerance, relative to the value plus a faint star's peak: stmap is stored as
             * float32, so d is known to ~2 pi 2^-24 = 4e-7 rad, and a star's Gaussian of
             * radius fp = 5e-3 rad changes by up to 4 x 4e-7 / fp = 3e-4 of itself within its
             * 4-radius cut. (The cut is a step of e^-8 of the star's peak: a pixel within
             * 4e-7 rad of a bright star's cut, a ~1 % chance per render, would exceed this;
             * none does for this catalogue, which measures 3e-5.) */
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(img.rgba[c][i] - rgb[c]) /
                                        (fabs(rgb[c]) + faint_peak));
            used++;
            if (rgb[1] > 0.1 * faint_peak) {
                stars++;
                /* The same lookup one pixel to the right: stars are ~1 pixel wide, so a
                 * misplaced stmap would not go unnoticed. */
                double d1[3], rgb1[3];
                if (hit[i + 1] == 0.0f) {
                    plate_dir(INCL * DEG, st_u[i + 1], st_v[i + 1], d1);
                    umb_sky_rgb(&sky, d1, time, fp, 0.0, nu, rgb1);
                    off_by_one += fabs(img.rgba[1][i] - rgb1[1]) > 0.2 * fabs(rgb[1]);
                }
            }
            if (img.rgba[1][i] > brightest) {
                brightest = img.rgba[1][i];
                memcpy(bright_dir, d, sizeof d);
            }
        }
    const double tol = 1e-3;
    printf("starfield: %d sky pixels, %d on stars, worst difference %.2e of (value + faint "
           "peak %.3g), tolerance %.0e; one pixel off: %d of %d star pixels differ > 20 %%\n",
           used, stars, worst, faint_peak, tol, off_by_one, stars);
    CHECK(used > 2000);
    CHECK(stars > 50);
    CHECK_NEAR(worst, 0.0, tol);
    CHECK(off_by_one > stars / 2);
    /* The brightest sky pixel looks at a catalogue star: one lies within the footprint of the
     * direction its stmap names. */
    umb_sky_star near[8];
    const int n = umb_sky_stars_near(&sky, bright_dir, 2.0 * fp, time, near, 8);
    printf("starfield: brightest sky pixel %.3g, %d catalogue star(s) within 2 footprints\n",
           brightest, n);
    CHECK(n >= 1);
    umb_sky_free(&sky);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

int main(void)
{
    snprintf(testdir, sizeof testdir, "%s/test_stmap_render.XXXXXX", UMBRA_BINARY_DIR);
    if (!mkdtemp(testdir)) {
        fprintf(stderr, "cannot create a test directory under %s: %s\n", UMBRA_BINARY_DIR,
                strerror(errno));
        return 1;
    }
    test_map();
    test_starfield();
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", testdir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", testdir);
    CHECK_DONE();
}
