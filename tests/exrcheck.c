/*
 * exrcheck.c - umbra-exrcheck: prints what an EXR file holds, for the end-to-end shell tests.
 *
 *   umbra-exrcheck FILE [--part N] [--channels] [--attrs] [--attr NAME] [--pixel X Y]
 *                       [--stats CHANNEL] [--count CHANNEL VALUE]
 *
 * Output (stable; one item per line, fields separated by one TAB or "key=value"):
 *   (no option)      file: / parts: / part: / name: (named parts only) / size: WxH /
 *                    compression: zip|zips|piz|rle|none|other / channels: N /
 *                    then "channel: NAME half|float" per channel
 *   --channels       NAME<TAB>half|float            (file order, i.e. sorted by name)
 *   --attrs          NAME<TAB>TYPE<TAB>VALUE        TYPE: string|float|double|int|chromaticities;
 *                    other attribute types show as string with their type name as value;
 *                    in VALUE, backslash, TAB, CR and newline are written \\ \t \r \n
 *   --attr NAME      VALUE (raw, unescaped); exit 1 if there is no such attribute
 *   --pixel X Y      CHANNEL=VALUE per channel; (0,0) is the top-left pixel
 *   --stats CHANNEL  min=A max=B mean=C nan=N inf=M (min/max/mean over the finite values,
 *                    "nan" when there are none)
 *   --count CHANNEL VALUE   number of pixels equal to VALUE (as a float; "nan" counts NaNs)
 * Numbers are printed in the shortest form that reads back to the same float (or double).
 * Several options may be given; they run in order. Exit 0 on success, 1 on an error (message
 * on stderr), 2 on a usage error.
 */
#include "io/exr.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *prog = "umbra-exrcheck";

static void usage(void)
{
    fprintf(stderr,
            "usage: %s FILE [--part N] [--channels] [--attrs] [--attr NAME] [--pixel X Y]\n"
            "       [--stats CHANNEL] [--count CHANNEL VALUE]\n",
            prog);
}

static int parse_int(const char *s, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < -2147483647L - 1 || v > 2147483647L)
        return -1;
    *out = (int)v;
    return 0;
}

/* Shortest decimal that reads back as the same float: stable, and 0.1f prints as 0.1. */
static void format_float(char *buf, size_t len, float v)
{
    if (isnan(v)) {
        snprintf(buf, len, "nan");
        return;
    }
    if (isinf(v)) {
        snprintf(buf, len, v < 0 ? "-inf" : "inf");
        return;
    }
    for (int prec = 1; prec <= 9; prec++) {
        snprintf(buf, len, "%.*g", prec, (double)v);
        if (strtof(buf, NULL) == v)
            return;
    }
}

static void format_double(char *buf, size_t len, double v)
{
    if (isnan(v)) {
        snprintf(buf, len, "nan");
        return;
    }
    if (isinf(v)) {
        snprintf(buf, len, v < 0 ? "-inf" : "inf");
        return;
    }
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, len, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

static const char *compression_name(int c)
{
    switch (c) {
    case UMB_EXR_ZIP: return "zip";
    case UMB_EXR_ZIPS: return "zips";
    case UMB_EXR_PIZ: return "piz";
    case UMB_EXR_RLE: return "rle";
    case UMB_EXR_NONE: return "none";
    default: return "other";
    }
}

/* One line per attribute, so control characters in strings are escaped. */
static void print_escaped(const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '\\': fputs("\\\\", stdout); break;
        case '\t': fputs("\\t", stdout); break;
        case '\n': fputs("\\n", stdout); break;
        case '\r': fputs("\\r", stdout); break;
        default: putchar(*s); break;
        }
    }
}

static int is_chromaticities(const umb_exr_image *img, const umb_exr_read_attr *a)
{
    return img->has_chromaticities && strcmp(a->name, "chromaticities") == 0;
}

static void print_chromaticities(const umb_exr_image *img)
{
    char num[64];
    for (int i = 0; i < 8; i++) {
        format_float(num, sizeof num, img->chromaticities[i]);
        printf("%s%s", i ? " " : "", num);
    }
}

/* The value of an attribute; escape selects the one-line form used by --attrs. */
static void print_attr_value(const umb_exr_image *img, const umb_exr_read_attr *a, int escape)
{
    char num[64];
    if (is_chromaticities(img, a)) {
        print_chromaticities(img);
        return;
    }
    switch (a->type) {
    case UMB_EXR_ATTR_STRING:
        if (escape)
            print_escaped(a->s ? a->s : "");
        else
            fputs(a->s ? a->s : "", stdout);
        break;
    case UMB_EXR_ATTR_FLOAT:
        format_float(num, sizeof num, (float)a->d);
        fputs(num, stdout);
        break;
    case UMB_EXR_ATTR_DOUBLE:
        format_double(num, sizeof num, a->d);
        fputs(num, stdout);
        break;
    case UMB_EXR_ATTR_INT:
        printf("%d", a->i);
        break;
    case UMB_EXR_ATTR_RATIONAL: /* write-only types: the reader reports them as strings */
    case UMB_EXR_ATTR_TIMECODE:
        break;
    }
}

static const char *attr_type_name(const umb_exr_image *img, const umb_exr_read_attr *a)
{
    if (is_chromaticities(img, a))
        return "chromaticities";
    switch (a->type) {
    case UMB_EXR_ATTR_STRING: return "string";
    case UMB_EXR_ATTR_FLOAT: return "float";
    case UMB_EXR_ATTR_DOUBLE: return "double";
    case UMB_EXR_ATTR_INT: return "int";
    case UMB_EXR_ATTR_RATIONAL: return "rational";
    case UMB_EXR_ATTR_TIMECODE: return "timecode";
    }
    return "?";
}

static const float *need_channel(const umb_exr_image *img, const char *file, const char *name)
{
    const float *d = umb_exr_find_channel(img, name);
    if (!d)
        fprintf(stderr, "%s: %s: no channel \"%s\"\n", prog, file, name);
    return d;
}

static void print_summary(const char *file, int nparts, int part, const umb_exr_image *img)
{
    printf("file: %s\n", file);
    printf("parts: %d\n", nparts);
    printf("part: %d\n", part);
    if (img->part_name)
        printf("name: %s\n", img->part_name);
    printf("size: %dx%d\n", img->width, img->height);
    printf("compression: %s\n", compression_name(img->compression));
    printf("channels: %d\n", img->nchannels);
    for (int c = 0; c < img->nchannels; c++)
        printf("channel: %s %s\n", img->channels[c].name,
               img->channels[c].stored_half ? "half" : "float");
}

static void print_stats(const umb_exr_image *img, const float *d)
{
    size_t n = (size_t)img->width * (size_t)img->height, nnan = 0, ninf = 0, nfin = 0;
    float lo = INFINITY, hi = -INFINITY;
    double sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        float v = d[i];
        if (isnan(v)) {
            nnan++;
        } else if (isinf(v)) {
            ninf++;
        } else {
            nfin++;
            sum += v;
            if (v < lo)
                lo = v;
            if (v > hi)
                hi = v;
        }
    }
    char a[64], b[64], c[64];
    format_float(a, sizeof a, nfin ? lo : NAN);
    format_float(b, sizeof b, nfin ? hi : NAN);
    format_double(c, sizeof c, nfin ? sum / (double)nfin : NAN);
    printf("min=%s max=%s mean=%s nan=%zu inf=%zu\n", a, b, c, nnan, ninf);
}

int main(int argc, char **argv)
{
    if (argc < 2 || argv[1][0] == '-') {
        usage();
        return 2;
    }
    const char *file = argv[1];
    int part = 0, actions = 0;

    /* First pass: validate the options and find --part, so actions can run in order. */
    for (int i = 2; i < argc; i++) {
        const char *o = argv[i];
        int need = 0;
        if (strcmp(o, "--part") == 0 || strcmp(o, "--attr") == 0 || strcmp(o, "--stats") == 0)
            need = 1;
        else if (strcmp(o, "--pixel") == 0 || strcmp(o, "--count") == 0)
            need = 2;
        else if (strcmp(o, "--channels") != 0 && strcmp(o, "--attrs") != 0) {
            fprintf(stderr, "%s: unknown option \"%s\"\n", prog, o);
            usage();
            return 2;
        }
        if (i + need >= argc) {
            fprintf(stderr, "%s: %s needs %d argument%s\n", prog, o, need, need > 1 ? "s" : "");
            return 2;
        }
        if (strcmp(o, "--part") == 0) {
            if (parse_int(argv[i + 1], &part) || part < 0) {
                fprintf(stderr, "%s: bad part number \"%s\"\n", prog, argv[i + 1]);
                return 2;
            }
        } else {
            actions++;
        }
        i += need;
    }

    char err[1024];
    int nparts = umb_exr_count_parts(file, err, sizeof err);
    if (nparts < 0) {
        fprintf(stderr, "%s: %s\n", prog, err);
        return 1;
    }
    umb_exr_image img;
    if (umb_exr_read(file, part, &img, err, sizeof err) != 0) {
        fprintf(stderr, "%s: %s\n", prog, err);
        return 1;
    }

    int rc = 0;
    if (!actions)
        print_summary(file, nparts, part, &img);

    for (int i = 2; i < argc && rc == 0; i++) {
        const char *o = argv[i];
        if (strcmp(o, "--part") == 0) {
            i += 1;
        } else if (strcmp(o, "--channels") == 0) {
            for (int c = 0; c < img.nchannels; c++)
                printf("%s\t%s\n", img.channels[c].name,
                       img.channels[c].stored_half ? "half" : "float");
        } else if (strcmp(o, "--attrs") == 0) {
            for (int a = 0; a < img.nattrs; a++) {
                printf("%s\t%s\t", img.attrs[a].name, attr_type_name(&img, &img.attrs[a]));
                print_attr_value(&img, &img.attrs[a], 1);
                putchar('\n');
            }
        } else if (strcmp(o, "--attr") == 0) {
            const char *name = argv[++i];
            const umb_exr_read_attr *a = umb_exr_find_attr(&img, name);
            if (!a) {
                fprintf(stderr, "%s: %s: no attribute \"%s\"\n", prog, file, name);
                rc = 1;
                break;
            }
            print_attr_value(&img, a, 0);
            putchar('\n');
        } else if (strcmp(o, "--pixel") == 0) {
            int x, y;
            if (parse_int(argv[i + 1], &x) || parse_int(argv[i + 2], &y)) {
                fprintf(stderr, "%s: bad pixel coordinates \"%s %s\"\n", prog, argv[i + 1],
                        argv[i + 2]);
                rc = 2;
                break;
            }
            i += 2;
            if (x < 0 || y < 0 || x >= img.width || y >= img.height) {
                fprintf(stderr, "%s: %s: pixel (%d,%d) outside the %dx%d image\n", prog, file,
                        x, y, img.width, img.height);
                rc = 1;
                break;
            }
            char num[64];
            for (int c = 0; c < img.nchannels; c++) {
                format_float(num, sizeof num,
                             img.channels[c].data[(size_t)y * (size_t)img.width + (size_t)x]);
                printf("%s=%s\n", img.channels[c].name, num);
            }
        } else if (strcmp(o, "--stats") == 0) {
            const float *d = need_channel(&img, file, argv[++i]);
            if (!d) {
                rc = 1;
                break;
            }
            print_stats(&img, d);
        } else if (strcmp(o, "--count") == 0) {
            const float *d = need_channel(&img, file, argv[i + 1]);
            const char *vs = argv[i + 2];
            i += 2;
            if (!d) {
                rc = 1;
                break;
            }
            char *end;
            float v = strtof(vs, &end);
            if (end == vs || *end) {
                fprintf(stderr, "%s: bad value \"%s\"\n", prog, vs);
                rc = 2;
                break;
            }
            size_t n = (size_t)img.width * (size_t)img.height, count = 0;
            for (size_t k = 0; k < n; k++)
                count += isnan(v) ? isnan(d[k]) != 0 : d[k] == v;
            printf("%zu\n", count);
        }
    }
    if (fflush(stdout) != 0 && rc == 0) {
        fprintf(stderr, "%s: cannot write output: %s\n", prog, strerror(errno));
        rc = 1;
    }
    umb_exr_image_free(&img);
    return rc;
}
