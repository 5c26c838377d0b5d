/*
 * test_stmap_render.c - the starfield and the map are sampled where stmap says.
 *
 * Whole renders (umb_render, as umbra-render runs it) of a small pinhole scene with
 * image.samples 1, so that each pixel's beauty ray is its stmap ray, checked against what a
 * compositor does with the stmap.R/G channels, using only what docs/sky.md promises. The
 * renderer draws each escaped ray over its own lensed beam; the test rebuilds that beam for
 * every pixel as render.c does (one-sided differences by the closed form, footprint.h) and
 * looks the sky up along the direction the plate's inverse formula gives (stmap.R, stmap.G):
 *
 *   map:       on sky pixels the beauty must be the sky module's lookup over the pixel's beam
 *              along that direction, the map turned by sky.rotation + drift time, with the
 *              camera's blueshift nu^4 = (1 - 2/r)^-2 and the exposure
 *              2^(output.exposure + sky.exposure); where the beam is below half a map texel
 *              (the renderer does not filter there) also the test's own bilinear lookup of the
 *              smooth analytic world map. And the compositor's path: the world map resampled
 *              into the view-centred plate (each texel = the map along the texel's direction),
 *              looked up bilinearly at each pixel's stmap as an STMap node does, must match the
 *              beauty to the error of that double resampling where the renderer does not
 *              filter, and within the filter's curvature bound everywhere.
 *   starfield: the sky module over the pixel's beam along that direction must be the beauty;
 *              the brightest sky pixel must look at a catalogue star.
 *   Lookups one pixel off, or over the unlensed footprint, must fail.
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
#include "aov/aov_table.h"
#include "io/exr.h"
#include "physics/constants.h"
#include "physics/geodesic.h"
#include "render/camera.h"
#include "render/footprint.h"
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
enum { W = 256, H = 160 };
/* The world map and the view-centred plate made from it. */
enum { MAP_W = 512, MAP_H = 256, PLATE_W = 1024, PLATE_H = 512 };
static const double R_CAM = 30.0, INCL = 70.0, FOV = 60.0;

static char testdir[512];

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* An orthonormal pair across the unit vector d. */
static void tangent_pair(const double d[3], double e1[3], double e2[3])
{
    const int ax = fabs(d[0]) < 0.6 ? 0 : (fabs(d[1]) < 0.6 ? 1 : 2);
    const double a[3] = {ax == 0, ax == 1, ax == 2};
    e1[0] = a[1] * d[2] - a[2] * d[1];
    e1[1] = a[2] * d[0] - a[0] * d[2];
    e1[2] = a[0] * d[1] - a[1] * d[0];
    const double n = sqrt(dot3(e1, e1));
    for (int k = 0; k < 3; k++)
        e1[k] /= n;
    e2[0] = d[1] * e1[2] - d[2] * e1[1];
    e2[1] = d[2] * e1[0] - d[0] * e1[2];
    e2[2] = d[0] * e1[1] - d[1] * e1[0];
}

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

/* ---- the renderer's beam (render.c, add_sky) ---- */

/* With image.samples 1 at spin 0 the beauty ray of a pixel is its centre ray, the stmap ray.
 * If it escaped, render.c draws the sky over its beam from one-sided differences
 * (umb_footprint_diff, neighbours UMB_FOOTPRINT_STEP pixels away), traced by the closed form
 * without the disk (its beam_opts: the scene's trace options with the disk off, escape
 * directions on, the analytic method, max_steps 10000), made a beam of
 * umb_footprint_share(1) of a pixel (umb_footprint_beam); where the differences fail (both
 * neighbours of an axis captured) it falls back to the unlensed footprint
 * 2 half_w / width sqrt(share / pi). The same, from the public APIs. */
typedef struct {
    umb_camera cam;
    umb_trace_opts opts;
    double share, footprint;
} beam_maker;

static void beam_maker_init(beam_maker *b, const umb_scene *sc)
{
    umb_camera_init(&b->cam, sc);
    memset(&b->opts, 0, sizeof b->opts);
    b->opts.method = UMB_INTEGRATOR_ANALYTIC;
    b->opts.tolerance = sc->integrator.tolerance;
    b->opts.step = sc->integrator.step;
    b->opts.max_steps = 10000;
    b->opts.disk = 0;
    b->opts.r_in = sc->disk.inner;
    b->opts.r_out = sc->disk.outer;
    b->opts.need_escape = 1;
    b->opts.r_start = fmax(1.5 * (sc->disk.enabled ? sc->disk.outer : 0.0), 40.0);
    b->opts.need_time = 0;
    b->share = umb_footprint_share(sc->image.samples);
    b->footprint = 2.0 * b->cam.half_w / sc->image.width * sqrt(b->share / UMB_PI);
}

/* umb_footprint_trace_fn: the escape direction of the ray through image point (px, py). */
static int beam_trace(void *vctx, double px, double py, double dir[3])
{
    const beam_maker *b = vctx;
    umb_camera_ray cr;
    umb_trace_result res;
    umb_camera_generate(&b->cam, px, py, &cr);
    umb_trace(&cr.geo.schw, &b->opts, &res);
    if (res.hit != UMB_HIT_SKY || !res.dir_valid)
        return 0;
    memcpy(dir, res.dir, sizeof res.dir);
    return 1;
}

/* Pixel (x, y)'s beam: 1 and *beam where the differences give one, 0 where the renderer uses
 * the unlensed footprint (beam then holds that isotropic footprint across dir). */
static int pixel_beam(const beam_maker *b, int x, int y, const double dir[3],
                      umb_sky_beam *beam)
{
    double jx[3], jy[3];
    long long rays = 0;
    if (umb_footprint_diff(beam_trace, (void *)b, x + 0.5, y + 0.5, UMB_FOOTPRINT_STEP, jx, jy,
                           &rays) == 0) {
        umb_footprint_beam(jx, jy, b->share, beam);
        return 1;
    }
    double e1[3], e2[3];
    tangent_pair(dir, e1, e2);
    for (int k = 0; k < 3; k++)
        beam->u[k] = b->footprint * e1[k], beam->v[k] = b->footprint * e2[k];
    return 0;
}

/* The renderer's lookup for that pixel's ray, along d. */
static void pixel_sky(const beam_maker *b, const umb_sky *sky, int lensed,
                      const umb_sky_beam *beam, const double d[3], double time,
                      double ln_scale, double nu, double rgb[3])
{
    if (lensed)
        umb_sky_rgb_beam(sky, d, time, beam, ln_scale, nu, rgb);
    else
        umb_sky_rgb(sky, d, time, b->footprint, ln_scale, nu, rgb);
}

/* The axes (rad) of the covariance r2 I + u u^T + v v^T across the unit d. */
static void beam_axes(const double d[3], const umb_sky_beam *beam, double r2, double *smax,
                      double *smin)
{
    double e1[3], e2[3];
    tangent_pair(d, e1, e2);
    const double u1 = dot3(beam->u, e1), u2 = dot3(beam->u, e2);
    const double v1 = dot3(beam->v, e1), v2 = dot3(beam->v, e2);
    const double s11 = r2 + u1 * u1 + v1 * v1, s22 = r2 + u2 * u2 + v2 * v2;
    const double s12 = u1 * u2 + v1 * v2;
    const double l1 = 0.5 * (s11 + s22) + hypot(0.5 * (s11 - s22), s12);
    *smax = sqrt(l1);
    *smin = sqrt(fmax((s11 * s22 - s12 * s12) / l1, 0.0));
}

/* The axes of the beam in the map's (lon, lat) plane, rad of latitude (docs/sky.md, the map's
 * footprint: D S D, D = diag(1 / cos lat, 1) in the (east, north) basis), where the map's
 * texels are pi / MAP_H square. */
static void map_axes(const double d[3], const umb_sky_beam *beam, double *major, double *minor)
{
    const double lon = atan2(d[1], d[0]), lat = atan2(d[2], hypot(d[0], d[1]));
    const double e[3] = {-sin(lon), cos(lon), 0.0};
    const double n[3] = {-sin(lat) * cos(lon), -sin(lat) * sin(lon), cos(lat)};
    const double ic = 1.0 / cos(lat);
    const double ue = dot3(beam->u, e) * ic, un = dot3(beam->u, n);
    const double ve = dot3(beam->v, e) * ic, vn = dot3(beam->v, n);
    const double t11 = ue * ue + ve * ve, t12 = ue * un + ve * vn, t22 = un * un + vn * vn;
    const double l1 = 0.5 * (t11 + t22) + hypot(0.5 * (t11 - t22), t12);
    *major = sqrt(l1);
    *minor = sqrt(fmax((t11 * t22 - t12 * t12) / l1, 0.0));
}

/* ---- the map ---- */

/* Every sky pixel's stmap direction and the renderer's beam for it. */
typedef struct {
    int sky;                /* physics.hit = 0 */
    double d[3];            /* the plate's inverse of (stmap.R, stmap.G) */
    double s, vm;           /* world map coordinates of d, the map turned */
    int lensed;
    umb_sky_beam beam;
    double major, minor;    /* the beam's axes on the map, texels */
    double spread;          /* a bound on the renderer's map filter's second moment, rad^2 */
    int flipped;            /* seen across the view axis: inside the Einstein ring */
} pixel_info;

static pixel_info px_info[W * H];

static void collect(const umb_image *img, const beam_maker *bm, double turn)
{
    const float *st_u = img->aov[UMB_CH_STMAP_R], *st_v = img->aov[UMB_CH_STMAP_G];
    const float *hit = img->aov[UMB_CH_HIT];
    for (int i = 0; i < W * H; i++) {
        pixel_info *p = &px_info[i];
        memset(p, 0, sizeof *p);
        p->sky = hit[i] == 0.0f;
        if (!p->sky)
            continue;
        plate_dir(INCL * DEG, st_u[i], st_v[i], p->d);
        world_coords(p->d, turn, &p->s, &p->vm);
        p->lensed = pixel_beam(bm, i % W, i / W, p->d, &p->beam);
        map_axes(p->d, &p->beam, &p->major, &p->minor);
        /* sky.c's map_rgb over this beam: taps spread evenly over 2 major (second moment
         * <= major^2 / 3), each a bilinear fetch at the level of sigma = max(minor,
         * major / 16) or the next (texels t <= 4 sigma; a tent of t over box means of t:
         * t^2 / 4 per axis, <= 8 sigma^2 for both) */
        const double sigma = fmax(p->minor, p->major / 16.0);
        p->spread = p->major * p->major / 3.0 + 8.0 * sigma * sigma;
        p->major /= UMB_PI / MAP_H, p->minor /= UMB_PI / MAP_H;
        /* the pixel's offset from the view axis on the screen, in the hole's frame: light
         * seen on the other side of the axis was bent past the hole's line of sight */
        const double sx = (2.0 * (i % W + 0.5) / W - 1.0) * bm->cam.half_w;
        const double sy = (1.0 - 2.0 * (i / W + 0.5) / H) * bm->cam.half_h;
        double t[3];
        for (int k = 0; k < 3; k++)
            t[k] = sx * bm->cam.right[k] + sy * bm->cam.up[k];
        p->flipped = dot3(t, p->d) < 0.0;
    }
}

/* A beam this much shorter than a texel on the map is filtered by nothing: sky.c's map_rgb
 * takes the mip level from the shorter axis, log2(2 sigma h / pi) <= 0 (level 0) for
 * sigma <= half a texel, and lround(2 major / texel) taps along the longer, one for
 * major < 0.75 texel; below half a texel both hold, and the lookup is one bilinear fetch of
 * the map itself at (lon, lat). */
#define POINT_MAJOR 0.5

enum { REF_RENDERER, REF_UNLENSED, REF_BILINEAR, REF_PLATE };

typedef struct {
    const umb_image *img;
    const beam_maker *bm;
    const umb_sky *sky;
    const latlong *map, *plate;
    double turn, time, ln_scale, nu;
} map_case;

/* Relative differences between the beauty and a reference at each sky pixel's stmap:
 *   REF_RENDERER: the renderer's own lookup (umb_sky_rgb_beam over the pixel's beam) along
 *                 the stmap's direction, exposure and blueshift included (scale unused);
 *   REF_UNLENSED: the same with the unlensed footprint instead of the lensed beam;
 *   REF_BILINEAR: the world map's bilinear value along that direction, times scale;
 *   REF_PLATE:    the plate STMapped at (stmap.R + du, stmap.G), times scale.
 * dx = 1 takes the right neighbour's stmap instead (a lookup one pixel off). point_only: only
 * pixels whose beam is below POINT_MAJOR texels. Each pixel is allowed tol + curv spread (its
 * filter's second moment). Returns the worst difference; *used counts the pixels compared,
 * *over those beyond their allowance, *ratio (may be NULL) is the worst difference over the
 * allowance. */
static double map_mismatch(const map_case *mc, int ref, double scale, double du, int dx,
                           int point_only, double tol, double curv, int *used, int *over,
                           double *ratio)
{
    const float *st_u = mc->img->aov[UMB_CH_STMAP_R], *st_v = mc->img->aov[UMB_CH_STMAP_G];
    double worst = 0.0, worst_ratio = 0.0;
    *used = *over = 0;
    for (int i = 0; i < W * H; i++) {
        const pixel_info *p = &px_info[i];
        if (!p->sky || (dx && (i % W + dx >= W || !px_info[i + dx].sky)))
            continue;
        if (point_only && !(p->major < POINT_MAJOR))
            continue;
        const pixel_info *q = &px_info[i + dx];
        const double v = st_v[i + dx];
        /* the plate's top and bottom texel rows are clamped by the STMap lookup */
        if (ref == REF_PLATE && fabs(v - 0.5) > 0.5 - 1.0 / PLATE_H)
            continue;
        double want[3];
        switch (ref) {
        case REF_RENDERER:
            pixel_sky(mc->bm, mc->sky, p->lensed, &p->beam, q->d, mc->time, mc->ln_scale,
                      mc->nu, want);
            break;
        case REF_UNLENSED:
            pixel_sky(mc->bm, mc->sky, 0, &p->beam, q->d, mc->time, mc->ln_scale, mc->nu,
                      want);
            break;
        case REF_BILINEAR:
            latlong_bilinear(mc->map, q->s, q->vm, want);
            break;
        default:
            latlong_bilinear(mc->plate, st_u[i + dx] + du, v, want);
            break;
        }
        double e = 0.0;
        for (int c = 0; c < 3; c++) {
            const double w = ref == REF_RENDERER || ref == REF_UNLENSED ? want[c]
                                                                        : want[c] * scale;
            e = fmax(e, fabs(mc->img->rgba[c][i] - w) / w);
        }
        const double allowed = tol + curv * p->spread;
        worst = fmax(worst, e);
        worst_ratio = fmax(worst_ratio, e / allowed);
        (*used)++;
        *over += e > allowed;
    }
    if (ratio)
        *ratio = worst_ratio;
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
    umb_sky_params p;
    umb_sky_params_defaults(&p);
    p.model = UMB_SKY_MAP;
    p.map_path = map_path, p.rotation = rotation, p.drift = drift, p.exposure = sky_exp;
    umb_sky sky;
    char err[512];
    if (umb_sky_init(&sky, &p, err, sizeof err) != 0) {
        fprintf(stderr, "sky: %s\n", err);
        CHECK(0);
        umb_image_free(&img);
        umb_scene_free(&sc);
        latlong_free(&map);
        return;
    }
    beam_maker bm;
    beam_maker_init(&bm, &sc);
    CHECK(!bm.cam.distant && bm.cam.st.kind == UMB_SPACETIME_SCHWARZSCHILD && sc.image.samples == 1);
    const double turn = rotation * DEG + drift * time;
    const double scale = pow(camera_nu(), 4) * pow(2.0, out_exp + sky_exp);
    collect(&img, &bm, turn);
    map_case mc = {&img, &bm, &sky, &map, NULL, turn, time,
                   umb_render_exposure(&sc) * UMB_LN2, camera_nu()};
    int used, over, n_other, over_other, lensed = 0, bent = 0, sky_px = 0;
    const double er[3] = {sin(INCL * DEG), 0.0, cos(INCL * DEG)};
    for (int i = 0; i < W * H; i++) {
        if (!px_info[i].sky)
            continue;
        sky_px++;
        lensed += px_info[i].lensed;
        /* with a 60-degree view, only light bent around the hole is seen more than 60
         * degrees from the view axis -e_r */
        bent += -dot3(px_info[i].d, er) < cos(60.0 * DEG);
    }
    /* 1. The renderer looked the map up where stmap says: the beauty is the renderer's own
     * lookup (umb_sky_rgb_beam over the pixel's beam, reproduced above) along the direction
     * of the plate's inverse of (stmap.R, stmap.G). Tolerance: the float32 beauty (6e-8)
     * and the float32 stmap, whose rounding (half a unit in the last place of u and v below
     * 1: 2 pi 2^-25 and pi 2^-25) moves the direction by up to 2.1e-7 rad, times the map's
     * slopes (<~ 2.5 per rad; the filtered map's are smaller): ~6e-7 relative. */
    const double tol = 3e-6;
    const double direct =
        map_mismatch(&mc, REF_RENDERER, 1.0, 0.0, 0, 0, tol, 0.0, &used, &over, NULL);
    printf("map: %d sky pixels (%d lensed beams, %d unlensed fallbacks; %d bent by more than "
           "60 degrees); beauty vs the renderer's lookup over the pixel's beam at stmap's "
           "direction: worst relative difference %.2e (tolerance %.0e)\n",
           used, lensed, sky_px - lensed, bent, direct, tol);
    CHECK(used > 8000);
    CHECK(bent > 400); /* the sky lensed around the hole is compared, not only the sky ahead */
    CHECK(lensed > used / 2);
    CHECK_NEAR(direct, 0.0, tol);
    /* The same lookup one pixel to the right, or over the unlensed footprint, is not it. */
    const double off = map_mismatch(&mc, REF_RENDERER, 1.0, 0.0, 1, 0, tol, 0.0, &n_other,
                                    &over_other, NULL);
    printf("map: the lookup at the right neighbour's stmap: %d of %d pixels beyond the "
           "tolerance (worst %.2e)\n", over_other, n_other, off);
    CHECK(over_other > 0.9 * n_other);
    const double unl = map_mismatch(&mc, REF_UNLENSED, 1.0, 0.0, 0, 0, tol, 0.0, &n_other,
                                    &over_other, NULL);
    printf("map: the lookup over the unlensed footprint: %d of %d pixels beyond the tolerance "
           "(worst %.2e)\n", over_other, n_other, unl);
    CHECK(over_other > 500 && unl > 0.1);

    /* 2. Where the beam is below POINT_MAJOR texels the renderer's lookup is the map itself,
     * bilinear at texel centres (sky.c, above): there the beauty / (nu^4 2^E) must be the
     * test's own bilinear lookup of the world map along the stmap's direction, turned by the
     * rotation and the drift, to the same tolerance. Some of these pixels see the sky across
     * the view axis (inside the Einstein ring: light bent past the hole). */
    const double point =
        map_mismatch(&mc, REF_BILINEAR, scale, 0.0, 0, 1, tol, 0.0, &used, &over, NULL);
    int point_flipped = 0;
    for (int i = 0; i < W * H; i++)
        point_flipped += px_info[i].sky && px_info[i].major < POINT_MAJOR && px_info[i].flipped;
    printf("map: %d sky pixels with beams below %.1f texel (%d of them inside the Einstein "
           "ring): beauty / (nu^4 2^E) vs the world map's bilinear value at stmap's "
           "direction: worst relative difference %.2e\n",
           used, POINT_MAJOR, point_flipped, point);
    CHECK(used > 8000);
    CHECK(point_flipped > 500);
    CHECK_NEAR(point, 0.0, tol);
    /* Without the camera's blueshift the sky would be 1/nu^4 = 13 % too dark. */
    CHECK(map_mismatch(&mc, REF_BILINEAR, pow(2.0, out_exp + sky_exp), 0.0, 0, 1, tol, 0.0,
                       &n_other, &over_other, NULL) > 0.1);

    /* 3. The compositor's path: the plate made from the world map, STMapped. */
    latlong plate;
    if (make_plate(&map, turn, PLATE_W, PLATE_H, &plate) == 0) {
        mc.plate = &plate;
        /* Where the renderer does not filter. Tolerance: the plate is a second bilinear
         * resampling of the bilinear world map, whose slope jumps by ~h_w |f''| at the map's
         * texel edges; the plate's bilinear misses a kink by up to ~(h_p / 4) of the jump:
         * (h_p h_w / 4) |f''| = 2.1e-4 with h_p = 2 pi / 1024, h_w = 2 pi / 512 and
         * |f''| <~ 11 (the sixfold wave), 7e-4 of the smallest value 0.34. A plate half a
         * texel off (the texel-centre convention's worth) costs |f'| h_p / 2, ~10x more, and
         * is checked to fail. */
        const double ptol = 1e-3;
        const double worst = map_mismatch(&mc, REF_PLATE, scale, 0.0, 0, 1, ptol, 0.0, &used,
                                          &over, NULL);
        printf("map: the plate STMapped vs the beauty on %d pixels with beams below %.1f "
               "texel: worst relative difference %.2e (tolerance %.0e)\n",
               used, POINT_MAJOR, worst, ptol);
        CHECK(used > 8000);
        CHECK_NEAR(worst, 0.0, ptol);
        const double slipped = map_mismatch(&mc, REF_PLATE, scale, 0.5 / PLATE_W, 0, 1, ptol,
                                            0.0, &n_other, &over_other, NULL);
        printf("map: the plate half a texel off: %.2e\n", slipped);
        CHECK(slipped > 5.0 * ptol);
        /* Everywhere: the renderer averages the map over the beam, an STMap looks it up at a
         * point. Both are exact on linear functions (the filter is symmetric about the
         * point), so to second order they differ by at most (1/2) max |H| times the filter's
         * second moment (spread, above), H the map's Hessian in (lon, lat): |H| <= 11.2 per
         * rad^2 and f >= 0.34 for this pattern (on a 400 x 400 grid), 16.5 relative per
         * rad^2; plus ptol for the resampling (and the bilinear kinks, as above). Near the
         * shadow the beam is tens of texels long and the two differ by up to the map's whole
         * range. */
        const double curv = 0.5 * 11.2 / 0.34;
        double ratio;
        const double all = map_mismatch(&mc, REF_PLATE, scale, 0.0, 0, 0, ptol, curv,
                                        &n_other, &over_other, &ratio);
        int beyond = 0;
        map_mismatch(&mc, REF_PLATE, scale, 0.0, 0, 0, ptol, 0.0, &n_other, &beyond, NULL);
        printf("map: the plate STMapped vs the beauty on all %d pixels: %d beyond %.0e, worst "
               "%.2e; worst %.2f of the filter's bound %.0e + %.1f spread\n",
               n_other, beyond, ptol, all, ratio, ptol, curv);
        CHECK(ratio <= 1.0);
        latlong_free(&plate);
    } else {
        CHECK(0);
    }
    umb_sky_free(&sky);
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
    beam_maker bm;
    beam_maker_init(&bm, &sc);
    CHECK(!bm.cam.distant && bm.cam.st.kind == UMB_SPACETIME_SCHWARZSCHILD && sc.image.samples == 1);
    const double ln_scale = umb_render_exposure(&sc) * UMB_LN2;
    const double r2 = p.star_radius * p.star_radius;
    const double nu = camera_nu();
    collect(&img, &bm, 0.0);
    /* The stmap's float32 rounding moves the direction by up to delta (above). */
    const double delta = 2.1e-7;
    double worst = 0.0, worst_ratio = 0.0, brightest = 0.0, bright_dir[3] = {0, 0, 1};
    double bright_smax = 0.0, tol_max = 0.0;
    int used = 0, stars = 0, off_by_one = 0, off_tol = 0, unlensed_off = 0, lensed = 0;
    int loose = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x + 1 < W; x++) { /* the last column has no right neighbour */
            const int i = y * W + x;
            const pixel_info *q = &px_info[i];
            if (!q->sky)
                continue;
            double rgb[3], smax, smin;
            pixel_sky(&bm, &sky, q->lensed, &q->beam, q->d, time, ln_scale, nu, rgb);
            beam_axes(q->d, &q->beam, r2, &smax, &smin);
            /* A faint-limit star's peak under this pixel's kernel (the isotropic kernel of
             * the same determinant), an absolute floor of the tolerance. */
            const double f_eq = sqrt(fmax(smax * smin - r2, 0.0));
            const double faint_peak =
                pow(2.0, sky_exp - umb_sky_faint_exposure(&sky, f_eq, ln_scale));
            /* Tolerance, relative to the value plus a faint star's peak: the kernel is a
             * Gaussian in the star's offset cut at Mahalanobis radius 4, so moving the lookup
             * by delta changes it by at most 4 delta / sigma_min of itself (sigma_min the
             * shorter axis of star_radius^2 + the beam); plus the float32 beauty. (The cut is
             * a step of e^-8 of the star's peak: a pixel within delta of a bright star's cut
             * would exceed this; none does for this catalogue.) */
            const double tol = 1e-5 + 4.0 * delta / smin;
            tol_max = fmax(tol_max, tol);
            loose += tol > 1e-3;
            double e = 0.0;
            for (int c = 0; c < 3; c++)
                e = fmax(e, fabs(img.rgba[c][i] - rgb[c]) / (fabs(rgb[c]) + faint_peak));
            worst = fmax(worst, e);
            worst_ratio = fmax(worst_ratio, e / tol);
            used++;
            lensed += q->lensed;
            if (rgb[1] > 0.1 * faint_peak) {
                stars++;
                /* The same lookup one pixel to the right: stars are ~1 pixel wide, so a
                 * misplaced stmap would not go unnoticed. */
                if (px_info[i + 1].sky) {
                    double rgb1[3];
                    pixel_sky(&bm, &sky, q->lensed, &q->beam, px_info[i + 1].d, time,
                              ln_scale, nu, rgb1);
                    off_by_one += fabs(img.rgba[1][i] - rgb1[1]) > 0.2 * fabs(rgb[1]);
                    off_tol += fabs(img.rgba[1][i] - rgb1[1]) > tol * (rgb1[1] + faint_peak);
                }
                /* And over the unlensed footprint: stars stretched into arcs and dimmed. */
                double rgb0[3];
                pixel_sky(&bm, &sky, 0, &q->beam, q->d, time, ln_scale, nu, rgb0);
                unlensed_off += fabs(img.rgba[1][i] - rgb0[1]) > 0.2 * fabs(rgb[1]);
            }
            if (img.rgba[1][i] > brightest) {
                brightest = img.rgba[1][i];
                memcpy(bright_dir, q->d, sizeof q->d);
                bright_smax = smax;
            }
        }
    printf("starfield: %d sky pixels (%d lensed beams), %d on stars; beauty vs the renderer's "
           "lookup over the pixel's beam at stmap's direction: worst %.2e of (value + faint "
           "peak), %.2f of the pixel's tolerance 1e-5 + 4 delta / sigma_min (at most %.1e; "
           "above 1e-3 on %d pixels)\n",
           used, lensed, stars, worst, worst_ratio, tol_max, loose);
    printf("starfield: one pixel off: %d of %d star pixels beyond their tolerance, %d differ "
           "> 20 %%; over the unlensed footprint: %d differ > 20 %%\n",
           off_tol, stars, off_by_one, unlensed_off);
    CHECK(used > 2000);
    CHECK(lensed > used / 2);
    CHECK(stars > 50);
    CHECK(worst_ratio <= 1.0);
    CHECK(off_tol > 0.8 * stars);
    CHECK(off_by_one > stars / 2);
    CHECK(unlensed_off > stars / 2);
    /* The brightest sky pixel looks at a catalogue star: one lies within two of its kernel's
     * longer radii of the direction its stmap names. */
    umb_sky_star near[8];
    const int n = umb_sky_stars_near(&sky, bright_dir, 2.0 * bright_smax, time, near, 8);
    printf("starfield: brightest sky pixel %.3g, %d catalogue star(s) within 2 of its kernel's "
           "radii (%.2e rad)\n", brightest, n, bright_smax);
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
