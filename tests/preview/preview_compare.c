/*
 * preview_compare.c - checks a preview snapshot (umbra-preview --snapshot) against the renderer's
 * EXR of the same scene at one sample per pixel (umbra-render --set image.samples=1).
 *
 *   preview_compare RENDER.exr PREVIEW.exr
 *
 * Requires (docs/preview.md):
 *   - physics.hit equal on >= 99.5% of the pixels, and every mismatch within one pixel of a
 *     class boundary: the preview's class occurs in the renderer's 3x3 neighbourhood;
 *   - where both hit the disk with the same physics.order: |delta physics.rhit| <= 1e-2 M and
 *     |delta physics.redshift| / g <= 1e-3, and the beauty within 2%: each of R, G, B within
 *     0.02 of the renderer's largest component (a pixel darker than 1e-4 of the image's
 *     brightest disk pixel is compared against that floor instead);
 *   - an order mismatch (both on the disk) only where the renderer's order changes within one
 *     pixel.
 *   preview_compare --look PREVIEW.exr DISPLAY.exr
 *
 * The look: the preview's look.R,G,B (its baked LUT applied to its own R,G,B) within 2 code
 * values (of 255) of DISPLAY.exr's R,G,B, umbra-tonemap's PNG of the same EXR read back as
 * floats (oiiotool PNG -> float EXR: code / 255 exactly).
 *   preview_compare --stars RENDER.exr PREVIEW.exr
 *
 * The starfield, over the pixels both see as sky (physics.hit 0), in Y (CIE luminance of the
 * ACEScg R, G, B):
 *   - the total within STAR_FLUX_TOL of the renderer's (every star's flux times its lensing
 *     magnification, summed: the kernels conserve flux);
 *   - every bright star (a local maximum of Y, at least STAR_BRIGHT of the brightest sky pixel,
 *     in either image, with no other of a third its peak within 2 pixels) where the lens map
 *     is linear over its 3x3 block (the renderer's stmap area element within STAR_LINEAR over
 *     it) has a local maximum within one pixel in
 *     the other image whose 3x3 flux is within STAR_FLUX_RATIO (a factor) of its own. Peaks
 *     are not compared: a star's image is a Gaussian of 0.56 pixels, and the renderer's one
 *     sample sits 0.19 pixels from the centre (footprint.h), which moves a peak by tens of %.
 * Prints the measured figures on one line (and each failing pixel with PREVIEW_COMPARE_VERBOSE
 * set); exits 1 when a requirement fails.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/exr.h"

#define CLASS_SHARE 0.995
#define RHIT_TOL 1e-2
#define G_TOL 1e-3
#define BEAUTY_TOL 0.02
#define DARK_FLOOR 1e-4

static const float *need(const umb_exr_image *img, const char *name, const char *path)
{
    const float *c = umb_exr_find_channel(img, name);
    if (!c)
        fprintf(stderr, "preview_compare: %s has no channel %s\n", path, name);
    return c;
}

/* Does value v occur in ch's 3x3 neighbourhood of (x, y)? */
static int near_value(const float *ch, int W, int H, int x, int y, float v)
{
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            const int xx = x + dx, yy = y + dy;
            if (xx >= 0 && yy >= 0 && xx < W && yy < H && ch[(size_t)yy * W + xx] == v)
                return 1;
        }
    return 0;
}

#define LOOK_TOL 2.0 /* code values of 255 */

static int compare_look(const char *prev, const char *disp)
{
    umb_exr_image a, b;
    char err[512];
    if (umb_exr_read(prev, 0, &a, err, sizeof err) != 0 ||
        umb_exr_read(disp, 0, &b, err, sizeof err) != 0) {
        fprintf(stderr, "preview_compare: %s\n", err);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "preview_compare: sizes differ\n");
        return 2;
    }
    const char *la[3] = {"look.R", "look.G", "look.B"}, *lb[3] = {"R", "G", "B"};
    const size_t n = (size_t)a.width * a.height;
    double worst = 0.0, sum = 0.0;
    long over = 0;
    for (int c = 0; c < 3; c++) {
        const float *x = need(&a, la[c], prev), *y = need(&b, lb[c], disp);
        if (!x || !y)
            return 2;
        for (size_t i = 0; i < n; i++) {
            const double d = 255.0 * fabs((double)x[i] - y[i]);
            worst = fmax(worst, d);
            sum += d;
            over += !(d <= LOOK_TOL);
            if (getenv("PREVIEW_COMPARE_VERBOSE") && !(d <= LOOK_TOL))
                printf("  pixel %zu,%zu %s: %.6g / %.6g\n", i % a.width, i / a.width, lb[c], x[i],
                       y[i]);
        }
    }
    const int ok = over == 0;
    printf("%s: look vs umbra-tonemap: max %.3f code values, mean %.3f, %ld over %.0f\n",
           ok ? "PASS" : "FAIL", worst, sum / (3.0 * n), over, LOOK_TOL);
    umb_exr_image_free(&a);
    umb_exr_image_free(&b);
    return ok ? 0 : 1;
}

#define STAR_FLUX_TOL 0.05
#define STAR_BRIGHT 0.05
#define STAR_FLUX_RATIO 1.25 /* a block holds 93-98% of a star, by where it falls in its pixel */
#define STAR_LINEAR 1.2
#define PI 3.14159265358979323846

/* Y of ACEScg: the middle row of AP1 -> XYZ (S-2014-004). */
static double luminance(const float *r, const float *g, const float *b, size_t i)
{
    return 0.2722287168 * r[i] + 0.6740817658 * g[i] + 0.0536895174 * b[i];
}

/* Is (x, y) a local maximum of Y among the sky pixels around it (ties count)? */
static int local_max(const double *Y, const float *hit, int W, int H, int x, int y)
{
    const double v = Y[(size_t)y * W + x];
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            const int xx = x + dx, yy = y + dy;
            if (xx >= 0 && yy >= 0 && xx < W && yy < H && hit[(size_t)yy * W + xx] == 0.0f &&
                Y[(size_t)yy * W + xx] > v)
                return 0;
        }
    return 1;
}

/* The renderer's escape direction at pixel i in its camera's frame (stmap.R, G: a rotation
 * of the hole frame's, which leaves the lens map's area element unchanged). */
static void stmap_dir(const float *u, const float *v, size_t i, double d[3])
{
    const double lon = 2.0 * PI * (u[i] - 0.5), lat = PI * (v[i] - 0.5);
    d[0] = cos(lat) * cos(lon), d[1] = cos(lat) * sin(lon), d[2] = sin(lat);
}

/* |J_x x J_y| at (x, y) from the neighbours' directions (central differences), 0 where a
 * neighbour is not sky. */
static double lens_area(const float *u, const float *v, const float *hit, int W, int H, int x,
                        int y)
{
    if (x < 1 || y < 1 || x >= W - 1 || y >= H - 1)
        return 0.0;
    double a[3], b[3], c[3], e[3];
    const size_t l = (size_t)y * W + x - 1, r = l + 2, t = (size_t)(y - 1) * W + x,
                 bo = (size_t)(y + 1) * W + x;
    if (hit[l] != 0.0f || hit[r] != 0.0f || hit[t] != 0.0f || hit[bo] != 0.0f)
        return 0.0;
    stmap_dir(u, v, l, a), stmap_dir(u, v, r, b), stmap_dir(u, v, t, c), stmap_dir(u, v, bo, e);
    double jx[3], jy[3];
    for (int k = 0; k < 3; k++)
        jx[k] = 0.5 * (b[k] - a[k]), jy[k] = 0.5 * (e[k] - c[k]);
    const double cx = jx[1] * jy[2] - jx[2] * jy[1], cy = jx[2] * jy[0] - jx[0] * jy[2],
                 cz = jx[0] * jy[1] - jx[1] * jy[0];
    return sqrt(cx * cx + cy * cy + cz * cz);
}

/* Is the lens map linear over the 3x3 block at (x, y): its area element within
 * STAR_LINEAR (a factor) over the block? Only there does one pixel's difference give the
 * beam (the preview's derivatives, the renderer's 1/8-pixel differences) to the same
 * magnification. */
static int lens_linear(const float *u, const float *v, const float *hit, int W, int H, int x,
                       int y)
{
    double lo = INFINITY, hi = 0.0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            const double a = lens_area(u, v, hit, W, H, x + dx, y + dy);
            lo = fmin(lo, a), hi = fmax(hi, a);
        }
    return lo > 0.0 && hi <= STAR_LINEAR * lo;
}

/* Y summed over the sky pixels of the 3x3 block around (x, y): a star's flux, whatever its
 * position inside the pixel (its image is a Gaussian of 0.56 pixels: the block holds 98%). */
static double block(const double *Y, const float *hit, int W, int H, int x, int y)
{
    double s = 0.0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            const int xx = x + dx, yy = y + dy;
            if (xx >= 0 && yy >= 0 && xx < W && yy < H && hit[(size_t)yy * W + xx] == 0.0f)
                s += Y[(size_t)yy * W + xx];
        }
    return s;
}

/* No other star (a local maximum of at least a third of this one) 2 pixels from (x, y): the
 * blocks of a close pair overlap, and which of them is the maximum depends on the sample. */
static int isolated(const double *Y, const float *hit, int W, int H, int x, int y)
{
    const double floor = Y[(size_t)y * W + x] / 3.0;
    for (int dy = -2; dy <= 2; dy++)
        for (int dx = -2; dx <= 2; dx++) {
            const int xx = x + dx, yy = y + dy;
            if ((abs(dx) < 2 && abs(dy) < 2) || xx < 0 || yy < 0 || xx >= W || yy >= H)
                continue;
            const size_t j = (size_t)yy * W + xx;
            if (hit[j] == 0.0f && Y[j] >= floor && local_max(Y, hit, W, H, xx, yy))
                return 0;
        }
    return 1;
}

/* The stars of image a (bright local maxima) matched in image b: a local maximum within one
 * pixel whose block flux is within STAR_FLUX_RATIO (a factor) of a's; returns the unmatched. */
static long match_stars(const double *Ya, const double *Yb, const float *hit, const float *su,
                        const float *sv, int W, int H, double floor_a, long *count, double *worst,
                        int verbose, const char *what)
{
    long bad = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const size_t i = (size_t)y * W + x;
            if (hit[i] != 0.0f || !(Ya[i] >= floor_a) || !local_max(Ya, hit, W, H, x, y) ||
                !lens_linear(su, sv, hit, W, H, x, y) || !isolated(Ya, hit, W, H, x, y))
                continue;
            (*count)++;
            const double fa = block(Ya, hit, W, H, x, y);
            double f = INFINITY, fb = 0.0;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= W || yy >= H ||
                        hit[(size_t)yy * W + xx] != 0.0f || !local_max(Yb, hit, W, H, xx, yy))
                        continue;
                    const double b = block(Yb, hit, W, H, xx, yy);
                    const double r = fmax(b / fa, fa / b);
                    if (r < f)
                        f = r, fb = b;
                }
            *worst = fmax(*worst, f);
            if (!(f <= STAR_FLUX_RATIO)) {
                bad++;
                if (verbose)
                    printf("  %s star at %d,%d: Y %.4g, flux %.4g, matched %.4g\n", what, x, y,
                           Ya[i], fa, fb);
            }
        }
    return bad;
}

static int compare_stars(const char *rpath, const char *ppath)
{
    umb_exr_image a, b;
    char err[512];
    if (umb_exr_read(rpath, 0, &a, err, sizeof err) != 0 ||
        umb_exr_read(ppath, 0, &b, err, sizeof err) != 0) {
        fprintf(stderr, "preview_compare: %s\n", err);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "preview_compare: sizes differ\n");
        return 2;
    }
    const char *names[] = {"physics.hit", "R", "G", "B"};
    const float *ca[4], *cb[4];
    for (int k = 0; k < 4; k++)
        if (!(ca[k] = need(&a, names[k], rpath)) || !(cb[k] = need(&b, names[k], ppath)))
            return 2;
    const float *su = need(&a, "stmap.R", rpath), *sv = need(&a, "stmap.G", rpath);
    if (!su || !sv)
        return 2;
    const int W = a.width, H = a.height;
    const size_t n = (size_t)W * H;
    double *Ya = calloc(n, sizeof *Ya), *Yb = calloc(n, sizeof *Yb);
    float *ha = malloc(n * sizeof *ha);
    if (!Ya || !Yb || !ha) {
        fprintf(stderr, "preview_compare: out of memory\n");
        return 2;
    }
    double ta = 0.0, tb = 0.0, peak = 0.0;
    long sky = 0;
    for (size_t i = 0; i < n; i++) {
        /* both must see sky: elsewhere a pixel is not compared (1 marks it off) */
        const int both = ca[0][i] == 0.0f && cb[0][i] == 0.0f;
        ha[i] = both ? 0.0f : 1.0f;
        if (!both)
            continue;
        sky++;
        Ya[i] = luminance(ca[1], ca[2], ca[3], i);
        Yb[i] = luminance(cb[1], cb[2], cb[3], i);
        ta += Ya[i], tb += Yb[i];
        peak = fmax(peak, Ya[i]);
    }
    const int verbose = getenv("PREVIEW_COMPARE_VERBOSE") != NULL;
    long na = 0, nb = 0;
    double worst = 1.0;
    const long bad =
        match_stars(Ya, Yb, ha, su, sv, W, H, STAR_BRIGHT * peak, &na, &worst, verbose,
                    "renderer") +
        match_stars(Yb, Ya, ha, su, sv, W, H, STAR_BRIGHT * peak, &nb, &worst, verbose,
                    "preview");
    const double dflux = ta > 0.0 ? fabs(tb / ta - 1.0) : INFINITY;
    const int ok = sky > 0 && na > 0 && dflux <= STAR_FLUX_TOL && bad == 0;
    printf("%s: %ld sky pixels: total Y %.6g / %.6g (%.3g%%); %ld + %ld bright stars, %ld "
           "unmatched within one pixel, worst flux ratio %.3g\n",
           ok ? "PASS" : "FAIL", sky, tb, ta, 100.0 * dflux, na, nb, bad, worst);
    free(Ya), free(Yb), free(ha);
    umb_exr_image_free(&a);
    umb_exr_image_free(&b);
    return ok ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (argc == 4 && !strcmp(argv[1], "--stars"))
        return compare_stars(argv[2], argv[3]);
    if (argc == 4 && !strcmp(argv[1], "--look"))
        return compare_look(argv[2], argv[3]);
    if (argc != 3) {
        fprintf(stderr, "usage: preview_compare RENDER.exr PREVIEW.exr\n"
                        "       preview_compare --look PREVIEW.exr DISPLAY.exr\n"
                        "       preview_compare --stars RENDER.exr PREVIEW.exr\n");
        return 2;
    }
    umb_exr_image a, b;
    char err[512];
    if (umb_exr_read(argv[1], 0, &a, err, sizeof err) != 0 ||
        umb_exr_read(argv[2], 0, &b, err, sizeof err) != 0) {
        fprintf(stderr, "preview_compare: %s\n", err);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "preview_compare: sizes differ: %dx%d and %dx%d\n", a.width, a.height,
                b.width, b.height);
        return 2;
    }
    const char *names[] = {"physics.hit", "physics.order", "physics.rhit", "physics.redshift",
                           "R", "G", "B"};
    const float *ca[7], *cb[7];
    for (int k = 0; k < 7; k++)
        if (!(ca[k] = need(&a, names[k], argv[1])) || !(cb[k] = need(&b, names[k], argv[2])))
            return 2;
    const int W = a.width, H = a.height;
    const int verbose = getenv("PREVIEW_COMPARE_VERBOSE") != NULL; /* each failing pixel */
    const size_t n = (size_t)W * H;
    double peak = 0.0;
    for (size_t i = 0; i < n; i++)
        if (ca[0][i] == 1.0f)
            for (int c = 4; c < 7; c++)
                peak = fmax(peak, fabs(ca[c][i]));
    long class_bad = 0, class_far = 0, order_bad = 0, order_far = 0, both = 0;
    long rhit_bad = 0, g_bad = 0, beauty_bad = 0;
    double dr_max = 0.0, dg_max = 0.0, db_max = 0.0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const size_t i = (size_t)y * W + x;
            if (ca[0][i] != cb[0][i]) {
                class_bad++;
                class_far += !near_value(ca[0], W, H, x, y, cb[0][i]);
                continue;
            }
            if (ca[0][i] != 1.0f)
                continue;
            if (ca[1][i] != cb[1][i]) {
                order_bad++;
                order_far += !near_value(ca[1], W, H, x, y, cb[1][i]);
                continue;
            }
            both++;
            const double dr = fabs(ca[2][i] - cb[2][i]);
            const double g = ca[3][i];
            const double dg = g > 0.0 ? fabs(ca[3][i] - cb[3][i]) / g : fabs(cb[3][i]);
            double ref = DARK_FLOOR * peak, db = 0.0;
            for (int c = 4; c < 7; c++)
                ref = fmax(ref, fabs(ca[c][i]));
            for (int c = 4; c < 7; c++)
                db = fmax(db, fabs(ca[c][i] - cb[c][i]) / ref);
            dr_max = fmax(dr_max, dr);
            dg_max = fmax(dg_max, dg);
            db_max = fmax(db_max, db);
            if (verbose && (!(dr <= RHIT_TOL) || !(dg <= G_TOL) || !(db <= BEAUTY_TOL)))
                printf("  pixel %d,%d order %g: rhit %.6g / %.6g, g %.6g / %.6g, beauty %.3g%%\n",
                       x, y, ca[1][i], ca[2][i], cb[2][i], ca[3][i], cb[3][i], 100.0 * db);
            rhit_bad += !(dr <= RHIT_TOL);
            g_bad += !(dg <= G_TOL);
            beauty_bad += !(db <= BEAUTY_TOL);
        }
    const double share = 1.0 - (double)class_bad / n;
    const int ok = share >= CLASS_SHARE && class_far == 0 && order_far == 0 && rhit_bad == 0 &&
                   g_bad == 0 && beauty_bad == 0 && both > 0;
    printf("%s: hit class equal on %.4f%% (%ld mismatches, %ld not at a boundary); "
           "order mismatches %ld (%ld not at a boundary); %ld disk pixels compared: "
           "max |dr| %.3g M, max |dg|/g %.3g, max beauty %.3g%s\n",
           ok ? "PASS" : "FAIL", 100.0 * share, class_bad, class_far, order_bad, order_far, both,
           dr_max, dg_max, 100.0 * db_max, "%");
    umb_exr_image_free(&a);
    umb_exr_image_free(&b);
    return ok ? 0 : 1;
}
