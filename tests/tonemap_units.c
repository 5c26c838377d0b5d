/*
 * tonemap_units.c - unit tests of the look stage (src/tonemap): colormap round trips (known
 * value -> known colour), false-colour ranges and no-value pixels, the chromaticities -> colour
 * space rule, output formats, and the OCIO bridge against the reference values of the ACES
 * 1.0 SDR/HDR output transforms (docs/tonemap.md; OpenColorIO 2.1.2); the memory estimate and
 * the encoder's report of an allocation failure; a default style for every channel of the table;
 * the displays' PNG colour chunks (CRC against the PNG specification's check value).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "aov/aov_table.h"
#include "check.h"
#include "tonemap/bridge.h"
#include "tonemap/budget.h"
#include "tonemap/display_tag.h"
#include "tonemap/legend.h"
#include "tonemap/channel_style.h"
#include "tonemap/colormap.h"
#include "tonemap/false_colour.h"
#include "tonemap/image.h"
#include "tonemap/output.h"
#include "tonemap/source_space.h"

#ifndef UMBRA_SOURCE_DIR
#define UMBRA_SOURCE_DIR "."
#endif

static const char *config = UMBRA_SOURCE_DIR "/ocio/config.ocio";

static long code8(float v)
{
    return lroundf(v * 255.0f);
}

/* The 8-bit codes of a colour, compared with the hex value everyone quotes for it. */
static void check_codes(const float rgb[3], long r, long g, long b, const char *what)
{
    if (code8(rgb[0]) != r || code8(rgb[1]) != g || code8(rgb[2]) != b) {
        fprintf(stderr, "%s: got (%ld,%ld,%ld), want (%ld,%ld,%ld)\n", what, code8(rgb[0]),
                code8(rgb[1]), code8(rgb[2]), r, g, b);
        check_failures++;
    }
}

static void test_colormaps(void)
{
    int rev = -1;
    CHECK(umb_colormap_find("viridis", &rev) && rev == 0);
    CHECK(umb_colormap_find("Viridis", NULL) == umb_colormap_find("viridis", NULL));
    CHECK(umb_colormap_find("cool-warm", NULL) == umb_colormap_find("coolwarm", NULL));
    CHECK(umb_colormap_find("magma_r", &rev) == umb_colormap_find("magma", NULL) && rev == 1);
    CHECK(umb_colormap_find("jet", NULL) == NULL);
    CHECK(umb_colormap_find("_r", NULL) == NULL);
    CHECK(umb_colormap_count() == 3);

    /* Every table entry comes back exactly at its own t. */
    for (int m = 0; m < umb_colormap_count(); m++) {
        const umb_colormap *cm = umb_colormap_at(m);
        int bad = 0;
        for (int k = 0; k < cm->n; k++) {
            float rgb[3];
            umb_colormap_eval(cm, (double)k / (double)(cm->n - 1), rgb);
            bad += rgb[0] != cm->rgb[k][0] || rgb[1] != cm->rgb[k][1] || rgb[2] != cm->rgb[k][2];
        }
        CHECK(bad == 0);
    }

    /* Published ends and centres: viridis #440154 .. #FDE725, magma #000004 .. #FCFDBF,
     * Moreland's cool-warm (59,76,192), (221,221,221), (180,4,38). */
    const umb_colormap *v = umb_colormap_find("viridis", NULL), *mg = umb_colormap_find("magma", NULL),
                       *cw = umb_colormap_find("coolwarm", NULL);
    float rgb[3];
    umb_colormap_eval(v, 0.0, rgb);
    check_codes(rgb, 0x44, 0x01, 0x54, "viridis(0)");
    umb_colormap_eval(v, 1.0, rgb);
    check_codes(rgb, 0xFD, 0xE7, 0x25, "viridis(1)");
    umb_colormap_eval(mg, 0.0, rgb);
    check_codes(rgb, 0x00, 0x00, 0x04, "magma(0)");
    umb_colormap_eval(mg, 1.0, rgb);
    check_codes(rgb, 0xFC, 0xFD, 0xBF, "magma(1)");
    umb_colormap_eval(cw, 0.0, rgb);
    check_codes(rgb, 59, 76, 192, "coolwarm(0)");
    umb_colormap_eval(cw, 0.5, rgb);
    check_codes(rgb, 221, 221, 221, "coolwarm(0.5)");
    umb_colormap_eval(cw, 1.0, rgb);
    check_codes(rgb, 180, 4, 38, "coolwarm(1)");

    /* Clamping, NaN, and linear interpolation between neighbours. */
    float lo[3], hi[3];
    umb_colormap_eval(v, -3.0, rgb);
    CHECK(rgb[0] == v->rgb[0][0] && rgb[2] == v->rgb[0][2]);
    umb_colormap_eval(v, NAN, rgb);
    CHECK(rgb[0] == v->rgb[0][0]);
    umb_colormap_eval(v, 7.0, hi);
    CHECK(hi[1] == v->rgb[255][1]);
    umb_colormap_eval(v, 0.5 / 255.0, rgb);
    umb_colormap_eval(v, 0.0, lo);
    umb_colormap_eval(v, 1.0 / 255.0, hi);
    CHECK_NEAR(rgb[1], 0.5 * (lo[1] + hi[1]), 1e-7);

    /* Lightness (here: sRGB luma) grows along the sequential maps. */
    for (int m = 0; m < 2; m++) {
        const umb_colormap *cm = umb_colormap_at(m);
        int down = 0;
        for (int k = 1; k < cm->n; k++) {
            double y0 = 0.2126 * cm->rgb[k - 1][0] + 0.7152 * cm->rgb[k - 1][1] +
                        0.0722 * cm->rgb[k - 1][2];
            double y1 = 0.2126 * cm->rgb[k][0] + 0.7152 * cm->rgb[k][1] + 0.0722 * cm->rgb[k][2];
            down += y1 < y0;
        }
        CHECK(down == 0);
    }
}

static void test_false_colour(void)
{
    char err[256];
    umb_false_colour_info info;
    const umb_channel_style *z = umb_channel_style_for("physics.redshift");
    const float g[4] = {0.0f, 0.8f, 1.1f, 1.0f}, hit[4] = {0, 1, 1, 1};

    /* Diverging about 1, over the disk pixels only. */
    CHECK(umb_false_colour_plan(g, hit, 4, z, NULL, NULL, &info, err, sizeof err) == 0);
    CHECK_NEAR(info.lo, 0.8, 1e-6);
    CHECK_NEAR(info.hi, 1.2, 1e-6);
    CHECK(info.valid == 3 && info.reversed == 1);
    CHECK(strcmp(info.cmap_name, "coolwarm_r") == 0);
    CHECK(strcmp(info.no_value, "physics.hit != 1") == 0);

    umb_picture p;
    CHECK(umb_false_colour_draw(g, hit, 4, 1, z, &info, &p) == 0);
    CHECK(memcmp(p.px, UMB_NO_VALUE_RGB, sizeof UMB_NO_VALUE_RGB) == 0); /* sky: no value */
    check_codes(p.px + 3, 180, 4, 38, "g = 0.8 (most redshifted) is red");
    check_codes(p.px + 9, 221, 221, 221, "g = 1 is the neutral centre");
    umb_picture_free(&p);

    /* Without physics.hit, 0 marks the pixels without a disk hit. */
    CHECK(umb_false_colour_plan(g, NULL, 4, z, NULL, NULL, &info, err, sizeof err) == 0);
    CHECK(info.valid == 3 && strcmp(info.no_value, "value == 0") == 0);

    /* A given range and map win over the style's. */
    const double r[2] = {0.0, 2.0};
    CHECK(umb_false_colour_plan(g, hit, 4, z, "viridis", r, &info, err, sizeof err) == 0);
    CHECK(info.lo == 0.0 && info.hi == 2.0 && info.reversed == 0);
    float rgb[3];
    umb_false_colour_of(&info, 2.0, rgb);
    check_codes(rgb, 0xFD, 0xE7, 0x25, "viridis at the top of --range");

    /* Fixed classes for physics.hit; a constant channel still gets a range with lo < hi. */
    const float cls[3] = {0, 1, 2};
    CHECK(umb_false_colour_plan(cls, cls, 3, umb_channel_style_for("physics.hit"), NULL, NULL,
                                &info, err, sizeof err) == 0);
    CHECK(info.lo == 0.0 && info.hi == 3.0);
    CHECK(info.classes && !strcmp(info.classes[0], "sky") && !strcmp(info.classes[2], "horizon") &&
          info.classes[4] == NULL);
    umb_false_colour_plan(cls, cls, 3, umb_channel_style_for("physics.order"), NULL, NULL, &info,
                          err, sizeof err);
    CHECK(info.classes == NULL && umb_channel_classes("my.channel") == NULL);
    const float k[2] = {5.0f, 5.0f};
    CHECK(umb_false_colour_plan(k, NULL, 2, umb_channel_style_for("my.channel"), NULL, NULL,
                                &info, err, sizeof err) == 0);
    CHECK(info.lo < 5.0 && info.hi > 5.0 && strcmp(info.cmap_name, "viridis") == 0);

    CHECK(umb_false_colour_plan(k, NULL, 2, z, "jet", NULL, &info, err, sizeof err) != 0);
    CHECK(strstr(err, "\"jet\"") && strstr(err, "viridis"));
}

/* Every channel of the table has its own style (not the fallback), with a colormap that exists,
 * in the table's order; the styles are docs/tonemap.md's "Defaults per channel". */
static void test_channel_styles(void)
{
    static const umb_channel_style want[] = {
        {"physics.rmin", "viridis", UMB_RANGE_AUTO, 0, 0, -1, 0},
        {"physics.redshift", "coolwarm_r", UMB_RANGE_SYMMETRIC, 1, 0, 1, 1},
        {"physics.doppler", "coolwarm_r", UMB_RANGE_SYMMETRIC, 1, 0, 1, 1},
        {"physics.hit", "viridis", UMB_RANGE_FIXED, 0, 3, -1, 0},
        {"physics.order", "magma", UMB_RANGE_AUTO, 0, 0, -1, 0},
        {"physics.rhit", "magma", UMB_RANGE_AUTO, 0, 0, 1, 1},
        {"impact.X", "coolwarm", UMB_RANGE_SYMMETRIC, 0, 0, -1, 0},
        {"impact.Y", "coolwarm", UMB_RANGE_SYMMETRIC, 0, 0, -1, 0},
        {"stmap.R", "viridis", UMB_RANGE_FIXED, 0, 1, 0, 0},
        {"stmap.G", "viridis", UMB_RANGE_FIXED, 0, 1, 0, 0},
        {"physics.time", "magma", UMB_RANGE_AUTO, 0, 0, 1, 1},
    };
    CHECK(sizeof want / sizeof want[0] == UMB_CH_COUNT);
    int n = 0;
    const char *const *order = umb_channel_style_order(&n);
    CHECK(n == UMB_CH_COUNT);
    for (int i = 0; i < UMB_CH_COUNT && i < n; i++) {
        const char *ch = umb_aov_table[i].channel;
        const umb_channel_style *st = umb_channel_style_for(ch);
        int rev;
        if (!st->channel || strcmp(st->channel, ch) != 0) {
            fprintf(stderr, "no style for the table's channel %s\n", ch);
            check_failures++;
            continue;
        }
        CHECK(strcmp(order[i], ch) == 0);
        CHECK(umb_colormap_find(st->colormap, &rev) != NULL);
        CHECK(st->valid_hit >= -1 && st->valid_hit <= 3);
        const umb_channel_style *w = &want[i];
        if (strcmp(w->channel, ch) || strcmp(w->colormap, st->colormap) || w->rule != st->rule ||
            w->a != st->a || w->b != st->b || w->valid_hit != st->valid_hit ||
            w->zero_is_none != st->zero_is_none) {
            fprintf(stderr, "style of %s: %s rule %d %g %g valid %d zero %d, want %s: %s\n", ch,
                    st->colormap, (int)st->rule, st->a, st->b, st->valid_hit, st->zero_is_none,
                    w->channel, w->colormap);
            check_failures++;
        }
    }
    CHECK(umb_channel_style_for("physics.bogus")->channel == NULL);
    CHECK(umb_channel_style_for(NULL)->channel == NULL);

    /* physics.time: a pinhole render's emission times are negative; sequential over the disk
     * pixels, the sky (hit 0, stored as 0) drawn as no value. */
    char err[256];
    umb_false_colour_info info;
    const float t[4] = {-61.5f, 0.0f, -48.25f, -55.0f}, hit[4] = {1, 0, 1, 1};
    CHECK(umb_false_colour_plan(t, hit, 4, umb_channel_style_for("physics.time"), NULL, NULL,
                                &info, err, sizeof err) == 0);
    CHECK(info.lo == -61.5 && info.hi == -48.25 && info.valid == 3 && info.reversed == 0);
    CHECK(strcmp(info.cmap_name, "magma") == 0);
    CHECK(strcmp(info.no_value, "physics.hit != 1") == 0);
}

static void test_source_space(void)
{
    const float ap1[8] = {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f};
    const float ap0[8] = {0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.077f, 0.32168f, 0.33767f};
    const float rec709[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    const float ap1_4[8] = {0.7130f, 0.2930f, 0.1650f, 0.8300f, 0.1280f, 0.0440f, 0.3217f, 0.3377f};
    CHECK(umb_source_space(ap1) && strcmp(umb_source_space(ap1), "ACEScg") == 0);
    CHECK(umb_source_space(ap0) && strcmp(umb_source_space(ap0), "ACES2065-1") == 0);
    CHECK(umb_source_space(ap1_4) && strcmp(umb_source_space(ap1_4), "ACEScg") == 0);
    CHECK(umb_source_space(rec709) == NULL);
}

static void test_output_and_picture(void)
{
    umb_depth d;
    CHECK(umb_output_depth("a.png", &d) == 0 && d == UMB_DEPTH_UINT8);
    CHECK(umb_output_depth("a.JPG", &d) == 0 && d == UMB_DEPTH_UINT8);
    CHECK(umb_output_depth("x/a.tiff", &d) == 0 && d == UMB_DEPTH_UINT16);
    CHECK(umb_output_depth("a.exr", &d) == 0 && d == UMB_DEPTH_HALF);
    CHECK(umb_output_depth("a.bmp", &d) != 0);
    CHECK(umb_output_depth("dir.png/file", &d) != 0);

    const float white[3] = {1, 1, 1}, red[3] = {1, 0, 0};
    umb_picture a, b;
    CHECK(umb_picture_alloc(&a, 4, 3, NULL) == 0);
    CHECK(umb_picture_alloc(&b, 2, 2, red) == 0);
    umb_picture_fill(&a, -1, -1, 2, 2, white); /* clipped to pixel (0,0) */
    umb_picture_blit(&a, &b, 3, 2);            /* clipped to pixel (3,2) */
    CHECK(a.px[0] == 1.0f && a.px[3] == 0.0f && a.px[3 * 4] == 0.0f);
    CHECK(a.px[3 * (2 * 4 + 3)] == 1.0f && a.px[3 * (2 * 4 + 3) + 1] == 0.0f);
    CHECK(a.px[3 * (2 * 4 + 2)] == 0.0f);
    umb_picture_free(&a);
    umb_picture_free(&b);
    CHECK(umb_picture_alloc(&a, 0, 3, NULL) != 0);
}

/* One grey through a display/view; returns the display value of R. */
static double through(const char *display, const char *view, const char *from, double grey,
                      double ev, umb_ocio_result *res)
{
    float px[3] = {(float)grey, (float)grey, (float)grey};
    umb_ocio_request rq = {config, from, display, view, NULL, ev, NULL};
    char err[512];
    if (umb_ocio_apply(&rq, px, 1, 3, res, err, sizeof err) != 0) {
        fprintf(stderr, "ocio: %s\n", err);
        check_failures++;
        return NAN;
    }
    /* grey stays grey (to float rounding in the 3x3 matrices) */
    CHECK_NEAR(px[1], px[0], 1e-6);
    CHECK_NEAR(px[2], px[0], 1e-6);
    return px[0];
}

static void test_ocio_bridge(void)
{
    const char *srgb = "sRGB - Display", *sdr = "ACES 1.0 - SDR Video";
    umb_ocio_result res;
    CHECK_NEAR(through(srgb, sdr, "ACEScg", 0.18, 0.0, &res), 0.35595, 2e-5);
    CHECK(code8((float)through(srgb, sdr, "ACEScg", 0.18, 0.0, &res)) == 91);
    CHECK(strcmp(res.colorspace, srgb) == 0 && !res.hdr && !res.data);
    CHECK_NEAR(through(srgb, sdr, "ACEScg", 1.0, 0.0, &res), 0.81197, 2e-5);
    CHECK_NEAR(through("Rec.1886 Rec.709 - Display", sdr, "ACEScg", 0.18, 0.0, &res), 0.38953,
               2e-5);
    CHECK_NEAR(through(srgb, "Un-tone-mapped", "ACEScg", 0.18, 0.0, &res), 0.46136, 2e-5);
    /* A neutral has the same values in AP0 and AP1 (same white): the same display value. */
    CHECK_NEAR(through(srgb, sdr, "ACES2065-1", 0.18, 0.0, &res), 0.35595, 2e-5);
    /* Exposure is scene-linear: +1 stop on 0.09 is 0.18. */
    CHECK_NEAR(through(srgb, sdr, "ACEScg", 0.09, 1.0, &res), through(srgb, sdr, "ACEScg", 0.18,
               0.0, &res), 2e-6);
    /* Raw passes data through untouched. */
    CHECK(through(srgb, "Raw", "ACEScg", 0.18, 0.0, &res) == 0.18f && res.data);
    through("Rec.2100-PQ - Display", "ACES 1.1 - HDR Video (1000 nits & P3 lim)", "ACEScg", 0.18,
            0.0, &res);
    CHECK(res.hdr && strcmp(res.colorspace, "Rec.2100-PQ - Display") == 0);

    char err[512];
    umb_ocio_request rq = {config, "ACEScg", "sRGB", sdr, NULL, 0.0, NULL};
    CHECK(umb_ocio_check(&rq, &res, err, sizeof err) != 0 && strstr(err, "no display \"sRGB\"") &&
          strstr(err, "\"sRGB - Display\"") && !strchr(err, '\n'));
    rq.display = srgb;
    rq.view = "ACES 1.1 - HDR Video (1000 nits & P3 lim)";
    CHECK(umb_ocio_check(&rq, &res, err, sizeof err) != 0 && strstr(err, "has no view"));
    rq.view = sdr;
    rq.look = "nope";
    CHECK(umb_ocio_check(&rq, &res, err, sizeof err) != 0 && strstr(err, "no look \"nope\""));
    rq.look = "ACES 1.3 Reference Gamut Compression";
    CHECK(umb_ocio_check(&rq, &res, err, sizeof err) == 0);
    rq.look = NULL;
    rq.from = "sRGB-ish";
    CHECK(umb_ocio_check(&rq, &res, err, sizeof err) != 0 && strstr(err, "no colour space"));
    rq.from = "ACEScg";
    rq.config = "/nonexistent/config.ocio";
    CHECK(umb_ocio_check(&rq, &res, err, sizeof err) != 0 && strstr(err, "/nonexistent/config"));
}

/* Bytes of address space in use (VmSize), for an RLIMIT_AS a little above it. */
static uint64_t vm_size(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    unsigned long long kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmSize: %llu kB", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return (uint64_t)kb * 1024;
}

static void test_memory(void)
{
    /* The 800 KB file of issue 10: 16384x8192, R, G, B. Beauty as PNG: 12 bytes a pixel read,
     * 12 for the picture, 3 (and a little) for the encoded file, 32 MiB for library scratch. */
    const umb_exr_header huge = {16384, 8192, 3, 0};
    const uint64_t n = 16384ull * 8192ull;
    const uint64_t beauty = umb_tonemap_need(UMB_RUN_BEAUTY, &huge, 0, UMB_DEPTH_UINT8);
    CHECK(beauty >= 27 * n && beauty < 28 * n + (64u << 20));
    CHECK(umb_tonemap_need(UMB_RUN_BEAUTY, &huge, 0, UMB_DEPTH_HALF) > beauty);
    CHECK(umb_tonemap_need(UMB_RUN_SHEET, &huge, 0, UMB_DEPTH_UINT8) > beauty + 12 * n);
    const umb_exr_header one = {16384, 8192, 1, 1};
    CHECK(umb_tonemap_need(UMB_RUN_AOV, &one, 1, UMB_DEPTH_UINT8) >
          umb_tonemap_need(UMB_RUN_AOV, &one, 0, UMB_DEPTH_UINT8) + 12 * n);
    /* sizes that do not fit say so instead of wrapping */
    const umb_exr_header wide = {INT32_MAX, INT32_MAX, 1000, 1000};
    CHECK(umb_tonemap_need(UMB_RUN_BEAUTY, &wide, 0, UMB_DEPTH_UINT16) == UINT64_MAX);
    CHECK(umb_tonemap_need(UMB_RUN_SHEET, &wide, 0, UMB_DEPTH_UINT8) == UINT64_MAX);
    CHECK(umb_oiio_encoded_bound(INT32_MAX, INT32_MAX, 3, UMB_DEPTH_UINT16) == SIZE_MAX);
    CHECK(umb_oiio_encoded_bound(0, 5, 3, UMB_DEPTH_UINT8) == SIZE_MAX);

    /* An allocation failure inside the encoder (std::bad_alloc) comes back as one line naming
     * the file and the size: in a child whose address space ends 4 MiB above what it uses. */
    if (UNDER_SANITIZER)
        return;
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        const int w = 2048, h = 2048;
        float *px = calloc((size_t)w * h * 3, sizeof *px);
        struct rlimit rl = {vm_size() + (4u << 20), vm_size() + (4u << 20)};
        if (!px || setrlimit(RLIMIT_AS, &rl) != 0)
            _exit(3);
        umb_encoded *enc = NULL;
        char err[512];
        int rc = umb_oiio_encode("/nonexistent/a.png", px, w, h, 3, UMB_DEPTH_UINT8, NULL, NULL,
                                 0, &enc, err, sizeof err);
        int ok = rc != 0 && !enc &&
                 strstr(err, "/nonexistent/a.png: out of memory encoding the picture "
                             "(4194304 pixels, 13 MiB)");
        if (!ok)
            fprintf(stderr, "encoder out of memory: rc %d: %s\n", rc, err);
        _exit(ok ? 0 : 1);
    }
    int status = 0;
    CHECK(pid > 0 && waitpid(pid, &status, 0) == pid && WIFEXITED(status) &&
          WEXITSTATUS(status) == 0);
}

/* physics.hit's legend is one swatch per class in the class's colour, not a continuous bar.
 * (Run last: drawing text loads the font, whose memory would upset test_memory's limit.) */
static void test_class_legend(void)
{
    const float cls[3] = {0, 1, 2};
    umb_false_colour_info info;
    char err[512];
    CHECK(umb_false_colour_plan(cls, cls, 3, umb_channel_style_for("physics.hit"), NULL, NULL,
                                &info, err, sizeof err) == 0);
    umb_picture leg;
    CHECK(umb_picture_alloc(&leg, 206, UMB_LEGEND_HEIGHT, NULL) == 0);
    if (umb_legend_draw(&leg, 0, 0, 206, &info, NULL, err, sizeof err) == 0) {
        /* bar 6..200 (194 px): 4 swatches of 47 px, 2 px apart; row 8 is inside the bar */
        for (int c = 0; c < 4; c++) {
            float want[3];
            umb_false_colour_of(&info, (double)c, want);
            const float *got = leg.px + 3 * (size_t)(8 * 206 + 6 + c * 49 + 23);
            CHECK(got[0] == want[0] && got[1] == want[1] && got[2] == want[2]);
        }
        const float *gap = leg.px + 3 * (size_t)(8 * 206 + 6 + 47);
        CHECK(gap[0] == UMB_SHEET_BACKGROUND[0]);
    } else {
        fprintf(stderr, "tonemap_units: no font, the class legend is not drawn: %s\n", err);
    }
    umb_picture_free(&leg);
}

static unsigned long be32(const unsigned char *p)
{
    return (unsigned long)p[0] << 24 | (unsigned long)p[1] << 16 | (unsigned long)p[2] << 8 | p[3];
}

static void test_display_tags(void)
{
    /* CRC-32 check value of "123456789" (ISO 3309); IEND's CRC as every PNG ends with it */
    CHECK(umb_png_crc((const unsigned char *)"123456789", 9, 0) == 0xcbf43926UL);
    CHECK(umb_png_crc((const unsigned char *)"IEND", 4, 0) == 0xae426082UL);
    const umb_display_tag *s = umb_display_tag_find("sRGB - Display");
    CHECK(s && s->transfer == UMB_TRANSFER_SRGB);
    CHECK(umb_display_tag_find("Raw") == NULL && umb_display_tag_find(NULL) == NULL);
    unsigned char b[128];
    size_t n = umb_display_png_chunks(s, b, sizeof b);
    CHECK(n == 44 + 16 + 13); /* cHRM (32 bytes), gAMA (4), sRGB (1), 12 each around */
    CHECK(be32(b) == 32 && !memcmp(b + 4, "cHRM", 4));
    CHECK(be32(b + 8) == 31270 && be32(b + 12) == 32900 && be32(b + 16) == 64000 &&
          be32(b + 36) == 6000); /* white first, blue y last (PNG 11.3.3.1) */
    CHECK(be32(b + 40) == umb_png_crc(b + 4, 36, 0));
    CHECK(!memcmp(b + 48, "gAMA", 4) && be32(b + 52) == 45455);
    CHECK(!memcmp(b + 64, "sRGB", 4) && b[68] == 0);
    const umb_display_tag *p3 = umb_display_tag_find("P3-D65 - Display");
    n = umb_display_png_chunks(p3, b, sizeof b);
    CHECK(n == 44 + 16 && be32(b + 16) == 68000 && be32(b + 52) == 38462); /* 1/2.6 */
    CHECK(umb_display_png_chunks(umb_display_tag_find("Rec.2100-PQ - Display"), b, sizeof b) == 0);
    CHECK(umb_display_png_chunks(s, b, 50) == 0); /* too small: nothing, not a partial chunk */
    const umb_display_tag *pq = umb_display_tag_find("Rec.2100-PQ - Display");
    CHECK(pq && pq->xy[0] == 0.708f && pq->xy[7] == 0.3290f);
}

int main(void)
{
    test_display_tags();
    test_colormaps();
    test_false_colour();
    test_channel_styles();
    test_source_space();
    test_output_and_picture();
    test_ocio_bridge();
    test_memory();
    test_class_legend();
    CHECK_DONE();
}
