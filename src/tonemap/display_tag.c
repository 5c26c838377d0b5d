/* display_tag.c - the displays' primaries and transfer functions (see display_tag.h). */
#include "tonemap/display_tag.h"

#include <math.h>
#include <string.h>

/* Primaries: ITU-R BT.709 (also sRGB), SMPTE EG 432-1 (P3-D65), ITU-R BT.2020/BT.2100; D65
 * white 0.3127, 0.3290. The transfer functions are those of the configs' display spaces. */
#define REC709 0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f
#define P3D65 0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f
#define REC2020 0.708f, 0.292f, 0.170f, 0.797f, 0.131f, 0.046f, 0.3127f, 0.3290f

static const umb_display_tag TAGS[] = {
    {"sRGB - Display", {REC709}, UMB_TRANSFER_SRGB, 0.0},
    {"Rec.1886 Rec.709 - Display", {REC709}, UMB_TRANSFER_POWER, 2.4},
    {"P3-D65 - Display", {P3D65}, UMB_TRANSFER_POWER, 2.6},
    {"Rec.2100-PQ - Display", {REC2020}, UMB_TRANSFER_PQ, 0.0},
    {"ST2084-P3-D65 - Display", {P3D65}, UMB_TRANSFER_PQ, 0.0},
};

const umb_display_tag *umb_display_tag_find(const char *colorspace)
{
    for (size_t i = 0; colorspace && i < sizeof TAGS / sizeof TAGS[0]; i++)
        if (!strcmp(TAGS[i].name, colorspace))
            return &TAGS[i];
    return NULL;
}

unsigned long umb_png_crc(const unsigned char *p, size_t n, unsigned long crc)
{
    crc ^= 0xffffffffUL;
    for (size_t i = 0; i < n; i++) {
        crc ^= p[i];
        for (int k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xedb88320UL & (0UL - (crc & 1)));
    }
    return crc ^ 0xffffffffUL;
}

static void put32(unsigned char *p, unsigned long v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* One chunk at buf (its type and n data bytes); returns its size, 0 if it does not fit. */
static size_t chunk(unsigned char *buf, size_t cap, const char *type, const unsigned char *data,
                    size_t n)
{
    if (cap < n + 12)
        return 0;
    put32(buf, (unsigned long)n);
    memcpy(buf + 4, type, 4);
    if (n)
        memcpy(buf + 8, data, n);
    put32(buf + 8 + n, umb_png_crc(buf + 4, n + 4, 0));
    return n + 12;
}

size_t umb_display_png_chunks(const umb_display_tag *t, unsigned char *buf, size_t cap)
{
    if (!t || t->transfer == UMB_TRANSFER_PQ)
        return 0;
    unsigned char d[32];
    size_t at = 0, n;
    /* cHRM: white x, y then red, green, blue x, y, each times 100000 */
    static const int order[8] = {6, 7, 0, 1, 2, 3, 4, 5};
    for (int i = 0; i < 8; i++)
        put32(d + 4 * i, (unsigned long)lround(t->xy[order[i]] * 100000.0));
    if (!(n = chunk(buf + at, cap - at, "cHRM", d, 32)))
        return 0;
    at += n;
    /* gAMA: the encoding exponent (1/gamma) times 100000; the sRGB chunk's is 45455 */
    put32(d, t->transfer == UMB_TRANSFER_SRGB ? 45455UL : (unsigned long)lround(100000.0 / t->gamma));
    if (!(n = chunk(buf + at, cap - at, "gAMA", d, 4)))
        return 0;
    at += n;
    if (t->transfer == UMB_TRANSFER_SRGB) {
        d[0] = 0; /* rendering intent: perceptual */
        if (!(n = chunk(buf + at, cap - at, "sRGB", d, 1)))
            return 0;
        at += n;
    }
    return at;
}
