/*
 * test_exr.c - round trips and failure modes of src/io/exr_writer.c / exr_reader.c.
 *
 * Everything happens in a fresh directory (mkdtemp) that is removed at the end. A few checks
 * use OpenEXRCore directly: to look at raw scanlines (row 0 must be EXR's y = 0, the top) and
 * to produce files our writer cannot (UINT channels, tiled parts).
 */
#include "io/exr.h"
#include "io/outfile.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <openexr.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef UMBRA_BINARY_DIR
#define UMBRA_BINARY_DIR "/tmp"
#endif

#include "check.h"

static char testdir[1024];

static void path_in(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", testdir, name);
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Number of entries in the test directory, and whether any looks like one of our temp files. */
static int dir_entries(int *temp_files)
{
    DIR *d = opendir(testdir);
    int n = 0;
    *temp_files = 0;
    if (!d)
        return -1;
    const struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        n++;
        if (strstr(e->d_name, ".tmp."))
            (*temp_files)++;
    }
    closedir(d);
    return n;
}

static void remove_testdir(void)
{
    DIR *d = opendir(testdir);
    if (!d)
        return;
    const struct dirent *e;
    char p[2048];
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        snprintf(p, sizeof p, "%s/%s", testdir, e->d_name);
        if (unlink(p) != 0)
            rmdir(p);
    }
    closedir(d);
    rmdir(testdir);
}

static unsigned char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    unsigned char *buf = NULL;
    size_t cap = 0, n = 0, got;
    do {
        if (n == cap) {
            cap = cap ? cap * 2 : 4096;
            unsigned char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = nb;
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
    } while (got > 0);
    fclose(f);
    *len = n;
    return buf;
}

static void spit(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        CHECK(fwrite(text, 1, len, f) == len);
        fclose(f);
    }
}

/* ---- test image ---- */

#define W 37
#define H 70   /* > 32 lines: several chunks for every compression, last one partial */
#define MAXCH 8

typedef struct {
    umb_exr_part parts[2];
    umb_exr_channel ch[2][MAXCH];
    umb_exr_attr attrs[2][8];
    float *data[2][MAXCH];
} test_image;

/* Exactly representable in half: multiples of 1/2 below 1024 (11 significant bits). */
static float half_exact_value(int c, int x, int y)
{
    return (float)(((c + 1) * 97 + y * W + x) % 2048) * 0.5f;
}

/* Not representable in half; compared to half precision. Distinct per channel. */
static float half_rounded_value(int c, int x, int y)
{
    return 0.01f + (float)(c + 1) * 1.7f + (float)x * 0.0371f + (float)y * 1.3137f;
}

static float float_value(int c, int x, int y)
{
    return (float)(c + 1) * 10000.0f + (float)(y * W + x) + 0.123456789f * (float)(c + 1);
}

static const char *part0_names[] = {"R", "G", "B", "A", "physics.rmin"};
static const umb_exr_pixel_type part0_types[] = {UMB_EXR_HALF, UMB_EXR_HALF, UMB_EXR_HALF,
                                                 UMB_EXR_HALF, UMB_EXR_FLOAT};
static const char *part1_names[] = {"stmap.R", "impact.X", "Z", "stmap.G"};
static const umb_exr_pixel_type part1_types[] = {UMB_EXR_HALF, UMB_EXR_FLOAT, UMB_EXR_FLOAT,
                                                 UMB_EXR_HALF};

/* Which generator a channel uses: float channels exact, half ones alternate exact/rounded. */
static float expected(int part, int c, int x, int y)
{
    int gc = part * 10 + c;
    umb_exr_pixel_type t = part == 0 ? part0_types[c] : part1_types[c];
    if (t == UMB_EXR_FLOAT)
        return float_value(gc, x, y);
    return (c % 2 == 0) ? half_exact_value(gc, x, y) : half_rounded_value(gc, x, y);
}

static void make_test_image(test_image *t)
{
    memset(t, 0, sizeof *t);
    for (int p = 0; p < 2; p++) {
        int n = p == 0 ? 5 : 4;
        for (int c = 0; c < n; c++) {
            float *d = malloc(sizeof(float) * W * H);
            if (!d)
                abort();
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++)
                    d[y * W + x] = expected(p, c, x, y);
            t->data[p][c] = d;
            t->ch[p][c].name = p == 0 ? part0_names[c] : part1_names[c];
            t->ch[p][c].type = p == 0 ? part0_types[c] : part1_types[c];
            t->ch[p][c].data = d;
        }
        t->parts[p].name = p == 0 ? "beauty" : "aovs";
        t->parts[p].width = W;
        t->parts[p].height = H;
        t->parts[p].channels = t->ch[p];
        t->parts[p].nchannels = n;
        t->parts[p].attrs = t->attrs[p];
    }
    /* Special values in a float channel must survive untouched. */
    t->data[0][4][5 * W + 3] = INFINITY;
    t->data[0][4][5 * W + 4] = -INFINITY;
    t->data[0][4][5 * W + 5] = NAN;

    umb_exr_attr *a = t->attrs[0];
    a[0] = (umb_exr_attr){.name = "umbra.version", .type = UMB_EXR_ATTR_STRING, .s = "0.1.0"};
    a[1] = (umb_exr_attr){.name = "umbra.spin", .type = UMB_EXR_ATTR_FLOAT, .d = 0.9375};
    a[2] = (umb_exr_attr){.name = "umbra.mass", .type = UMB_EXR_ATTR_DOUBLE, .d = 1.0 / 3.0};
    a[3] = (umb_exr_attr){.name = "umbra.samples", .type = UMB_EXR_ATTR_INT, .i = -7};
    a[4] = (umb_exr_attr){.name = "umbra.scene", .type = UMB_EXR_ATTR_STRING,
                          .s = "black_hole:\n  spin: 0.9\n\tend"};
    t->parts[0].nattrs = 5;
    t->parts[0].has_chromaticities = 1;
    const float rec709[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    memcpy(t->parts[0].chromaticities, rec709, sizeof rec709);

    a = t->attrs[1];
    a[0] = (umb_exr_attr){.name = "umbra.version", .type = UMB_EXR_ATTR_STRING, .s = "aov-part"};
    a[1] = (umb_exr_attr){.name = "umbra.fov", .type = UMB_EXR_ATTR_FLOAT, .d = -12.5};
    a[2] = (umb_exr_attr){.name = "umbra.r_obs", .type = UMB_EXR_ATTR_DOUBLE, .d = 1e300};
    a[3] = (umb_exr_attr){.name = "umbra.seed", .type = UMB_EXR_ATTR_INT, .i = 2147483647};
    a[4] = (umb_exr_attr){.name = "umbra.empty", .type = UMB_EXR_ATTR_STRING, .s = ""};
    t->parts[1].nattrs = 5;
}

static void free_test_image(test_image *t)
{
    for (int p = 0; p < 2; p++)
        for (int c = 0; c < MAXCH; c++)
            free(t->data[p][c]);
}

static int same_float(float a, float b)
{
    return isnan(a) ? isnan(b) : a == b;
}

/* Half rounding error is at most half an ulp: 2^-11 relative for normal values. */
static int same_half(float want, float got)
{
    return fabsf(got - want) <= fabsf(want) * (1.0f / 2048.0f) + 1e-7f;
}

/* Compares a read image with the part that was written: sizes, every pixel, attributes. */
static void check_part(const umb_exr_part *want, const umb_exr_image *got, const char *ctx)
{
    CHECK_MSG(got->width == want->width && got->height == want->height, "%s: size %dx%d", ctx,
              got->width, got->height);
    CHECK_MSG(got->nchannels == want->nchannels, "%s: %d channels", ctx, got->nchannels);
    if (want->name)
        CHECK_MSG(got->part_name && strcmp(got->part_name, want->name) == 0, "%s: part name %s",
                  ctx, got->part_name ? got->part_name : "(null)");
    if (got->width != want->width || got->height != want->height)
        return;
    for (int c = 0; c < want->nchannels; c++) {
        const umb_exr_channel *wc = &want->channels[c];
        const float *g = umb_exr_find_channel(got, wc->name);
        CHECK_MSG(g != NULL, "%s: channel %s missing", ctx, wc->name);
        if (!g)
            continue;
        for (int k = 0; k < got->nchannels; k++)
            if (strcmp(got->channels[k].name, wc->name) == 0)
                CHECK_MSG(got->channels[k].stored_half == (wc->type == UMB_EXR_HALF),
                          "%s: channel %s stored_half=%d", ctx, wc->name,
                          got->channels[k].stored_half);
        int bad = 0;
        for (int y = 0; y < want->height && !bad; y++)
            for (int x = 0; x < want->width && !bad; x++) {
                float a = wc->data[y * want->width + x], b = g[y * want->width + x];
                int ok = wc->type == UMB_EXR_FLOAT ? same_float(a, b) : same_half(a, b);
                if (!ok) {
                    bad = 1;
                    CHECK_MSG(ok, "%s: channel %s pixel (%d,%d): wrote %.9g, read %.9g", ctx,
                              wc->name, x, y, a, b);
                }
            }
    }
    for (int i = 0; i < want->nattrs; i++) {
        const umb_exr_attr *wa = &want->attrs[i];
        const umb_exr_read_attr *ga = umb_exr_find_attr(got, wa->name);
        CHECK_MSG(ga != NULL, "%s: attribute %s missing", ctx, wa->name);
        if (!ga)
            continue;
        CHECK_MSG(ga->type == wa->type, "%s: attribute %s type %d", ctx, wa->name, ga->type);
        switch (wa->type) {
        case UMB_EXR_ATTR_STRING:
            CHECK_MSG(ga->s && strcmp(ga->s, wa->s) == 0, "%s: attribute %s = \"%s\"", ctx,
                      wa->name, ga->s ? ga->s : "(null)");
            break;
        case UMB_EXR_ATTR_FLOAT:
            CHECK_MSG(ga->d == (double)(float)wa->d, "%s: attribute %s = %.17g", ctx, wa->name,
                      ga->d);
            break;
        case UMB_EXR_ATTR_DOUBLE:
            CHECK_MSG(ga->d == wa->d, "%s: attribute %s = %.17g", ctx, wa->name, ga->d);
            break;
        case UMB_EXR_ATTR_INT:
            CHECK_MSG(ga->i == wa->i, "%s: attribute %s = %d", ctx, wa->name, ga->i);
            break;
        case UMB_EXR_ATTR_RATIONAL: /* write-only: not in this test's files */
        case UMB_EXR_ATTR_TIMECODE:
            break;
        }
    }
    CHECK_MSG(got->has_chromaticities == want->has_chromaticities, "%s: has_chromaticities %d",
              ctx, got->has_chromaticities);
    if (want->has_chromaticities && got->has_chromaticities)
        for (int i = 0; i < 8; i++)
            CHECK_MSG(got->chromaticities[i] == want->chromaticities[i],
                      "%s: chromaticities[%d] = %.9g", ctx, i, got->chromaticities[i]);
}

static const char *compression_name(umb_exr_compression c)
{
    switch (c) {
    case UMB_EXR_ZIP: return "zip";
    case UMB_EXR_ZIPS: return "zips";
    case UMB_EXR_PIZ: return "piz";
    case UMB_EXR_RLE: return "rle";
    case UMB_EXR_NONE: return "none";
    }
    return "?";
}

/* ---- tests ---- */

static void test_two_parts(const test_image *t)
{
    char path[1100], err[512];
    path_in(path, sizeof path, "two.exr");
    int rc = umb_exr_write(path, t->parts, 2, UMB_EXR_ZIP, err, sizeof err);
    CHECK_MSG(rc == 0, "write: %s", err);
    CHECK(umb_exr_count_parts(path, err, sizeof err) == 2);

    umb_exr_image img;
    CHECK_MSG(umb_exr_read(path, 0, &img, err, sizeof err) == 0, "read part 0: %s", err);
    check_part(&t->parts[0], &img, "two.exr part 0");
    CHECK(img.compression == UMB_EXR_ZIP);
    /* The library's own attributes are listed too; non-native types as their type name. */
    const umb_exr_read_attr *a = umb_exr_find_attr(&img, "dataWindow");
    CHECK(a && a->type == UMB_EXR_ATTR_STRING && a->s && strcmp(a->s, "box2i") == 0);
    a = umb_exr_find_attr(&img, "chromaticities");
    CHECK(a && a->type == UMB_EXR_ATTR_STRING && a->s && strcmp(a->s, "chromaticities") == 0);
    a = umb_exr_find_attr(&img, "name");
    CHECK(a && a->type == UMB_EXR_ATTR_STRING && a->s && strcmp(a->s, "beauty") == 0);
    a = umb_exr_find_attr(&img, "type");
    CHECK(a && a->type == UMB_EXR_ATTR_STRING && a->s && strcmp(a->s, "scanlineimage") == 0);
    a = umb_exr_find_attr(&img, "pixelAspectRatio");
    CHECK(a && a->type == UMB_EXR_ATTR_FLOAT && a->d == 1.0);
    CHECK(umb_exr_find_attr(&img, "no.such.attr") == NULL);
    CHECK(umb_exr_find_channel(&img, "no.such.channel") == NULL);
    /* Channels come back sorted by name (the file's order), whatever order they were given. */
    for (int c = 1; c < img.nchannels; c++)
        CHECK(strcmp(img.channels[c - 1].name, img.channels[c].name) < 0);
    umb_exr_image_free(&img);
    CHECK(img.channels == NULL && img.attrs == NULL && img.nchannels == 0);
    umb_exr_image_free(&img); /* idempotent */

    CHECK_MSG(umb_exr_read(path, 1, &img, err, sizeof err) == 0, "read part 1: %s", err);
    check_part(&t->parts[1], &img, "two.exr part 1");
    umb_exr_image_free(&img);

    err[0] = '\0';
    CHECK(umb_exr_read(path, 2, &img, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "part 2 out of range") != NULL, "err: %s", err);
    CHECK(img.channels == NULL && img.nchannels == 0);
    err[0] = '\0';
    CHECK(umb_exr_read(path, -1, &img, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "out of range") != NULL, "err: %s", err);
}

static void test_all_compressions(const test_image *t)
{
    const umb_exr_compression all[] = {UMB_EXR_ZIP, UMB_EXR_ZIPS, UMB_EXR_PIZ, UMB_EXR_RLE,
                                       UMB_EXR_NONE};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
        char name[64], path[1100], err[512], ctx[128];
        snprintf(name, sizeof name, "comp_%s.exr", compression_name(all[i]));
        path_in(path, sizeof path, name);
        CHECK_MSG(umb_exr_write(path, t->parts, 2, all[i], err, sizeof err) == 0, "%s: %s",
                  name, err);
        for (int p = 0; p < 2; p++) {
            umb_exr_image img;
            snprintf(ctx, sizeof ctx, "%s part %d", name, p);
            CHECK_MSG(umb_exr_read(path, p, &img, err, sizeof err) == 0, "%s: %s", ctx, err);
            check_part(&t->parts[p], &img, ctx);
            CHECK_MSG(img.compression == (int)all[i], "%s: compression %d", ctx,
                      img.compression);
            umb_exr_image_free(&img);
        }
        /* Single-part file with the same compression: no part name required or reported. */
        umb_exr_part single = t->parts[1];
        single.name = NULL;
        snprintf(name, sizeof name, "single_%s.exr", compression_name(all[i]));
        path_in(path, sizeof path, name);
        CHECK_MSG(umb_exr_write(path, &single, 1, all[i], err, sizeof err) == 0, "%s: %s",
                  name, err);
        CHECK(umb_exr_count_parts(path, err, sizeof err) == 1);
        umb_exr_image img;
        CHECK_MSG(umb_exr_read(path, 0, &img, err, sizeof err) == 0, "%s: %s", name, err);
        check_part(&single, &img, name);
        CHECK(img.part_name == NULL);
        umb_exr_image_free(&img);
    }
}

/* Row 0 of the caller's data must be EXR's y = 0, the top scanline: look at raw chunks. */
static void test_row0_is_top(void)
{
    enum { w = 5, h = 4 };
    float data[w * h];
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            data[y * w + x] = (float)(y * 10 + x);
    umb_exr_channel ch = {.name = "Y", .data = data, .type = UMB_EXR_FLOAT};
    umb_exr_part part = {.width = w, .height = h, .channels = &ch, .nchannels = 1};
    char path[1100], err[512];
    path_in(path, sizeof path, "rows.exr");
    CHECK_MSG(umb_exr_write(path, &part, 1, UMB_EXR_NONE, err, sizeof err) == 0, "%s", err);

    exr_context_t ctxt = NULL;
    CHECK(exr_start_read(&ctxt, path, NULL) == EXR_ERR_SUCCESS);
    if (!ctxt)
        return;
    exr_attr_box2i_t dw;
    CHECK(exr_get_data_window(ctxt, 0, &dw) == EXR_ERR_SUCCESS);
    CHECK(dw.min.x == 0 && dw.min.y == 0 && dw.max.x == w - 1 && dw.max.y == h - 1);
    exr_lineorder_t lo;
    CHECK(exr_get_lineorder(ctxt, 0, &lo) == EXR_ERR_SUCCESS && lo == EXR_LINEORDER_INCREASING_Y);
    for (int y = 0; y < h; y += h - 1) {   /* first and last scanline */
        exr_chunk_info_t ci;
        CHECK(exr_read_scanline_chunk_info(ctxt, 0, y, &ci) == EXR_ERR_SUCCESS);
        CHECK(ci.start_y == y && ci.height == 1 && ci.packed_size == sizeof(float) * w);
        unsigned char raw[sizeof(float) * w];
        if (ci.packed_size != sizeof raw)
            continue;
        CHECK(exr_read_chunk(ctxt, 0, &ci, raw) == EXR_ERR_SUCCESS);
        for (int x = 0; x < w; x++) {
            /* EXR is little-endian; assemble the float portably. */
            uint32_t bits = (uint32_t)raw[4 * x] | (uint32_t)raw[4 * x + 1] << 8 |
                            (uint32_t)raw[4 * x + 2] << 16 | (uint32_t)raw[4 * x + 3] << 24;
            float v;
            memcpy(&v, &bits, sizeof v);
            CHECK_MSG(v == data[y * w + x], "file y=%d x=%d holds %g, want %g", y, x, v,
                      data[y * w + x]);
        }
    }
    exr_finish(&ctxt);

    umb_exr_image img;
    CHECK_MSG(umb_exr_read(path, 0, &img, err, sizeof err) == 0, "%s", err);
    const float *y0 = umb_exr_find_channel(&img, "Y");
    CHECK(y0 && y0[0] == 0.0f && y0[w - 1] == 4.0f && y0[(h - 1) * w] == 30.0f);
    umb_exr_image_free(&img);
}

static void test_nonexistent_dir(const test_image *t)
{
    char path[1100], err[512], sub[1100];
    int tmpf, before = dir_entries(&tmpf);
    path_in(path, sizeof path, "no/such/dir/x.exr");
    path_in(sub, sizeof sub, "no");
    err[0] = '\0';
    CHECK(umb_exr_write(path, t->parts, 2, UMB_EXR_ZIP, err, sizeof err) != 0);
    CHECK_MSG(strncmp(err, path, strlen(path)) == 0 && strstr(err, "cannot write") &&
                  strstr(err, strerror(ENOENT)),
              "err: %s", err);
    CHECK(strchr(err, '\n') == NULL);
    CHECK(!file_exists(sub));
    CHECK(dir_entries(&tmpf) == before && tmpf == 0);
}

static void test_failed_write_keeps_old(const test_image *t)
{
    char path[1100], err[512];
    path_in(path, sizeof path, "keep.exr");
    umb_exr_part small = t->parts[0];
    small.name = NULL;
    small.height = 3;
    CHECK_MSG(umb_exr_write(path, &small, 1, UMB_EXR_ZIP, err, sizeof err) == 0, "%s", err);
    size_t oldlen = 0;
    unsigned char *old = slurp(path, &oldlen);
    CHECK(old != NULL && oldlen > 0);
    int tmpf, before = dir_entries(&tmpf);

    /* 1. The library refuses an attribute that clashes with a required one (after the
     *    temporary file exists). */
    umb_exr_attr clash = {.name = "compression", .type = UMB_EXR_ATTR_STRING, .s = "zip"};
    umb_exr_part bad = t->parts[0];
    bad.name = NULL;
    bad.attrs = &clash;
    bad.nattrs = 1;
    err[0] = '\0';
    CHECK(umb_exr_write(path, &bad, 1, UMB_EXR_ZIP, err, sizeof err) != 0);
    CHECK_MSG(strncmp(err, path, strlen(path)) == 0 && strstr(err, "cannot write"), "err: %s",
              err);

    /* 2. A real I/O error half way: the file size limit (EFBIG) stops the pixel data. */
    struct rlimit lim, small_lim;
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    CHECK(getrlimit(RLIMIT_FSIZE, &lim) == 0);
    small_lim = lim;
    small_lim.rlim_cur = 4096;
    CHECK(setrlimit(RLIMIT_FSIZE, &small_lim) == 0);
    umb_exr_part big = t->parts[0];
    big.name = NULL;
    err[0] = '\0';
    int rc = umb_exr_write(path, &big, 1, UMB_EXR_NONE, err, sizeof err);
    CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
    signal(SIGXFSZ, old_handler);
    CHECK(rc != 0);
    CHECK_MSG(strncmp(err, path, strlen(path)) == 0 && strstr(err, strerror(EFBIG)), "err: %s",
              err);
    CHECK(strchr(err, '\n') == NULL);

    /* 3. Permission denied (only meaningful when not root). */
    if (geteuid() != 0) {
        CHECK(chmod(testdir, 0555) == 0);
        err[0] = '\0';
        rc = umb_exr_write(path, &big, 1, UMB_EXR_ZIP, err, sizeof err);
        CHECK(chmod(testdir, 0755) == 0);
        CHECK(rc != 0);
        CHECK_MSG(strstr(err, strerror(EACCES)) != NULL, "err: %s", err);
    }

    size_t newlen = 0;
    unsigned char *now = slurp(path, &newlen);
    CHECK(now && newlen == oldlen && memcmp(now, old, oldlen) == 0);
    CHECK(dir_entries(&tmpf) == before && tmpf == 0);
    free(old);
    free(now);

    /* Nothing pending now: harmless. */
    umb_outfile_remove_all();
    CHECK(file_exists(path));

    /* A successful write replaces the file, with the usual permissions (0666 minus umask). */
    CHECK_MSG(umb_exr_write(path, &big, 1, UMB_EXR_PIZ, err, sizeof err) == 0, "%s", err);
    umb_exr_image img;
    CHECK_MSG(umb_exr_read(path, 0, &img, err, sizeof err) == 0, "%s", err);
    CHECK(img.height == H && img.compression == UMB_EXR_PIZ);
    umb_exr_image_free(&img);
    mode_t mask = umask(022);
    umask(mask);
    struct stat st;
    CHECK(stat(path, &st) == 0 && (st.st_mode & 0777) == (0666 & ~mask));
    CHECK(dir_entries(&tmpf) == before && tmpf == 0);
}

/* A signal in the middle of a write: the handler's umb_outfile_remove_all() removes the
 * temporary file, so nothing at all is left. SIGXFSZ from a file size limit is the signal. */
static void on_sigxfsz(int sig)
{
    (void)sig;
    umb_outfile_remove_all();
    _exit(42);
}

static void test_abort_pending(const test_image *t)
{
    char path[1100];
    path_in(path, sizeof path, "aborted.exr");
    int tmpf, before = dir_entries(&tmpf);
    fflush(NULL);
    pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid == 0) {
        struct rlimit lim;
        signal(SIGXFSZ, on_sigxfsz);
        if (getrlimit(RLIMIT_FSIZE, &lim) == 0) {
            lim.rlim_cur = 4096;
            setrlimit(RLIMIT_FSIZE, &lim);
        }
        umb_exr_part big = t->parts[0];
        big.name = NULL;
        char err[512];
        umb_exr_write(path, &big, 1, UMB_EXR_NONE, err, sizeof err);
        _exit(1); /* the signal should have ended us */
    }
    int status = 0;
    CHECK(waitpid(pid, &status, 0) == pid);
    CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 42, "child status %d", status);
    CHECK(!file_exists(path));
    CHECK(dir_entries(&tmpf) == before && tmpf == 0);
}

static void test_bad_inputs(const test_image *t)
{
    char path[1100], err[512];
    int tmpf, before = dir_entries(&tmpf);
    path_in(path, sizeof path, "bad.exr");

    /* 32-byte channel name: refused with a clear message; 31 bytes is fine. */
    const char *long32 = "abcdefghijklmnopqrstuvwxyz.12345";
    const char *long31 = "abcdefghijklmnopqrstuvwxyz.1234";
    CHECK(strlen(long32) == 32 && strlen(long31) == 31);
    float px[4] = {1, 2, 3, 4};
    umb_exr_channel ch = {.name = long32, .data = px, .type = UMB_EXR_FLOAT};
    umb_exr_part part = {.width = 2, .height = 2, .channels = &ch, .nchannels = 1};
    err[0] = '\0';
    CHECK(umb_exr_write(path, &part, 1, UMB_EXR_ZIP, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, long32) && strstr(err, "31"), "err: %s", err);
    CHECK(!file_exists(path));
    ch.name = long31;
    CHECK_MSG(umb_exr_write(path, &part, 1, UMB_EXR_ZIP, err, sizeof err) == 0, "%s", err);
    umb_exr_image img;
    CHECK_MSG(umb_exr_read(path, 0, &img, err, sizeof err) == 0, "%s", err);
    const float *d = umb_exr_find_channel(&img, long31);
    CHECK(d && d[0] == 1 && d[3] == 4);
    umb_exr_image_free(&img);
    CHECK(unlink(path) == 0);

    /* Several parts need names; duplicate channel names; no parts; bad compression. */
    umb_exr_part two[2] = {t->parts[0], t->parts[1]};
    two[1].name = NULL;
    err[0] = '\0';
    CHECK(umb_exr_write(path, two, 2, UMB_EXR_ZIP, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "no name") != NULL, "err: %s", err);
    umb_exr_channel dup[2] = {{.name = "R", .data = px, .type = UMB_EXR_HALF},
                              {.name = "R", .data = px, .type = UMB_EXR_FLOAT}};
    part.channels = dup;
    part.nchannels = 2;
    err[0] = '\0';
    CHECK(umb_exr_write(path, &part, 1, UMB_EXR_ZIP, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "duplicate") != NULL, "err: %s", err);
    err[0] = '\0';
    CHECK(umb_exr_write(path, t->parts, 0, UMB_EXR_ZIP, err, sizeof err) != 0 && err[0]);
    err[0] = '\0';
    CHECK(umb_exr_write(path, t->parts, 1, (umb_exr_compression)99, err, sizeof err) != 0 &&
          err[0]);
    CHECK(!file_exists(path));
    CHECK(dir_entries(&tmpf) == before && tmpf == 0);
}

static void test_bad_files(void)
{
    char path[1100], err[512];
    umb_exr_image img;

    path_in(path, sizeof path, "missing.exr");
    err[0] = '\0';
    CHECK(umb_exr_read(path, 0, &img, err, sizeof err) != 0);
    CHECK_MSG(strncmp(err, path, strlen(path)) == 0 && strstr(err, strerror(ENOENT)), "err: %s",
              err);
    err[0] = '\0';
    CHECK(umb_exr_count_parts(path, err, sizeof err) == -1 && err[0]);

    path_in(path, sizeof path, "text.exr");
    spit(path, "hello, this is not an image\n", 28);
    err[0] = '\0';
    CHECK(umb_exr_read(path, 0, &img, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "not an OpenEXR file") != NULL, "err: %s", err);
    err[0] = '\0';
    CHECK(umb_exr_count_parts(path, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "not an OpenEXR file") != NULL, "err: %s", err);

    path_in(path, sizeof path, "empty.exr");
    spit(path, "", 0);
    err[0] = '\0';
    CHECK(umb_exr_read(path, 0, &img, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "not an OpenEXR file") != NULL, "err: %s", err);

    /* Right magic, garbage after it. */
    path_in(path, sizeof path, "garbage.exr");
    spit(path, "\x76\x2f\x31\x01\x02\x00\x00\x00garbage garbage garbage", 31);
    err[0] = '\0';
    CHECK(umb_exr_read(path, 0, &img, err, sizeof err) != 0 && err[0]);
    CHECK(strchr(err, '\n') == NULL);

    /* A directory. */
    err[0] = '\0';
    CHECK(umb_exr_read(testdir, 0, &img, err, sizeof err) != 0 && err[0]);
    CHECK(img.nchannels == 0 && img.channels == NULL);
}

/* A truncated file must fail (or at worst read), never crash or leak. */
static void test_truncated(const test_image *t)
{
    char path[1100], cut[1100], err[512];
    path_in(path, sizeof path, "full.exr");
    path_in(cut, sizeof cut, "cut.exr");
    CHECK_MSG(umb_exr_write(path, t->parts, 2, UMB_EXR_ZIP, err, sizeof err) == 0, "%s", err);
    size_t len = 0;
    unsigned char *all = slurp(path, &len);
    CHECK(all && len > 100);
    if (!all)
        return;
    spit(cut, (const char *)all, len / 2);
    free(all);
    umb_exr_image img;
    err[0] = '\0';
    int rc = umb_exr_read(cut, 1, &img, err, sizeof err);
    CHECK_MSG(rc != 0 && err[0] && strchr(err, '\n') == NULL, "rc %d err: %s", rc, err);
    if (rc == 0)
        umb_exr_image_free(&img);
}

/* ---- files our writer cannot make: UINT channels, a tiled part ---- */

static exr_result_t write_foreign(const char *path, int tiled)
{
    enum { w = 16, h = 12 };
    static uint32_t ids[w * h];
    static float f[w * h];
    for (int i = 0; i < w * h; i++) {
        ids[i] = (uint32_t)i * 1000u + 7u;
        f[i] = (float)i * 0.25f;
    }
    exr_context_t ctxt = NULL;
    int idx = 0;
    exr_result_t rv = exr_start_write(&ctxt, path, EXR_WRITE_FILE_DIRECTLY, NULL);
    if (rv)
        return rv;
    rv = exr_add_part(ctxt, NULL, tiled ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE, &idx);
    if (!rv)
        rv = exr_initialize_required_attr_simple(ctxt, idx, w, h, EXR_COMPRESSION_ZIPS);
    if (!rv)
        rv = exr_add_channel(ctxt, idx, "id", EXR_PIXEL_UINT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (!rv)
        rv = exr_add_channel(ctxt, idx, "f", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (!rv && tiled)
        rv = exr_set_tile_descriptor(ctxt, idx, 8, 8, EXR_TILE_ONE_LEVEL, EXR_TILE_ROUND_DOWN);
    if (!rv)
        rv = exr_attr_set_v2i(ctxt, idx, "foreign.v2i", &(exr_attr_v2i_t){{{3, 4}}});
    if (!rv)
        rv = exr_write_header(ctxt);
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    int init = 0;
    int nchunks = tiled ? 4 : h;   /* 2x2 tiles of 8x8, or h scanline chunks (ZIPS: 1 line) */
    for (int n = 0; n < nchunks && !rv; n++) {
        exr_chunk_info_t ci;
        int x0 = tiled ? (n % 2) * 8 : 0, y0 = tiled ? (n / 2) * 8 : n;
        rv = tiled ? exr_write_tile_chunk_info(ctxt, idx, n % 2, n / 2, 0, 0, &ci)
                   : exr_write_scanline_chunk_info(ctxt, idx, n, &ci);
        if (!rv)
            rv = init ? exr_encoding_update(ctxt, idx, &ci, &enc)
                      : exr_encoding_initialize(ctxt, idx, &ci, &enc);
        if (rv)
            break;
        for (int k = 0; k < enc.channel_count; k++) {
            exr_coding_channel_info_t *c = &enc.channels[k];
            int is_id = strcmp(c->channel_name, "id") == 0;
            c->user_data_type = is_id ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
            c->user_bytes_per_element = 4;
            c->user_pixel_stride = 4;
            c->user_line_stride = 4 * w;
            c->encode_from_ptr = is_id ? (const uint8_t *)(ids + y0 * w + x0)
                                       : (const uint8_t *)(f + y0 * w + x0);
        }
        if (!init && !(rv = exr_encoding_choose_default_routines(ctxt, idx, &enc)))
            init = 1;
        if (!rv)
            rv = exr_encoding_run(ctxt, idx, &enc);
    }
    if (init)
        exr_encoding_destroy(ctxt, &enc);
    exr_result_t frv = exr_finish(&ctxt);
    return rv ? rv : frv;
}

static void test_foreign_files(void)
{
    char path[1100], err[512];
    umb_exr_image img;

    path_in(path, sizeof path, "uint.exr");
    CHECK(write_foreign(path, 0) == EXR_ERR_SUCCESS);
    CHECK_MSG(umb_exr_read(path, 0, &img, err, sizeof err) == 0, "%s", err);
    const float *id = umb_exr_find_channel(&img, "id"), *f = umb_exr_find_channel(&img, "f");
    CHECK(id && f && img.width == 16 && img.height == 12);
    CHECK(img.compression == UMB_EXR_ZIPS);
    if (id && f)
        for (int i = 0; i < 16 * 12; i++) {
            CHECK_MSG(id[i] == (float)((uint32_t)i * 1000u + 7u), "id[%d] = %.9g", i, id[i]);
            CHECK_MSG(f[i] == (float)i * 0.25f, "f[%d] = %.9g", i, f[i]);
        }
    const umb_exr_read_attr *a = umb_exr_find_attr(&img, "foreign.v2i");
    CHECK(a && a->type == UMB_EXR_ATTR_STRING && a->s && strcmp(a->s, "v2i") == 0);
    CHECK(!img.has_chromaticities);
    umb_exr_image_free(&img);

    path_in(path, sizeof path, "tiled.exr");
    CHECK(write_foreign(path, 1) == EXR_ERR_SUCCESS);
    CHECK(umb_exr_count_parts(path, err, sizeof err) == 1);
    err[0] = '\0';
    CHECK(umb_exr_read(path, 0, &img, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "tiled") != NULL, "err: %s", err);
}

int main(void)
{
    snprintf(testdir, sizeof testdir, "%s/test_exr.XXXXXX", UMBRA_BINARY_DIR);
    if (!mkdtemp(testdir)) {
        fprintf(stderr, "%s:%d: cannot create a test directory under %s: %s\n", __FILE__,
                __LINE__, UMBRA_BINARY_DIR, strerror(errno));
        return 1;
    }
    test_image t;
    make_test_image(&t);

    test_two_parts(&t);
    test_all_compressions(&t);
    test_row0_is_top();
    test_nonexistent_dir(&t);
    test_failed_write_keeps_old(&t);
    test_abort_pending(&t);
    test_bad_inputs(&t);
    test_bad_files();
    test_truncated(&t);
    test_foreign_files();

    free_test_image(&t);
    remove_testdir();
    if (check_failures) {
        fprintf(stderr, "test_exr: %d check(s) failed\n", check_failures);
        return 1;
    }
    printf("test_exr: all checks passed\n");
    return 0;
}
