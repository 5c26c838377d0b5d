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

int main(int argc, char **argv)
{
    if (argc == 4 && !strcmp(argv[1], "--look"))
        return compare_look(argv[2], argv[3]);
    if (argc != 3) {
        fprintf(stderr, "usage: preview_compare RENDER.exr PREVIEW.exr\n"
                        "       preview_compare --look PREVIEW.exr DISPLAY.exr\n");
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
