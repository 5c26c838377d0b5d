/*
 * display_tag.h - what an output file says about the display colour space its pixels are in.
 *
 * umbra-tonemap writes display-referred pixels; a reader that is not told the display takes
 * them as sRGB (PNG) or as scene-linear (EXR). The table names the ACES config's displays by
 * name, with their primaries and transfer function, and builds the PNG colour chunks
 * (PNG specification, third edition, sections 11.3.2: cHRM, gAMA, sRGB) and the EXR
 * chromaticities from them. Unknown names (another config's, the Raw view) get no tag.
 */
#ifndef UMBRA_TONEMAP_DISPLAY_TAG_H
#define UMBRA_TONEMAP_DISPLAY_TAG_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    UMB_TRANSFER_SRGB,  /* IEC 61966-2-1 piecewise curve */
    UMB_TRANSFER_POWER, /* a pure power law, display = code^gamma (BT.1886 with black 0, P3 2.6) */
    UMB_TRANSFER_PQ     /* SMPTE ST 2084 */
} umb_transfer;

typedef struct {
    const char *name;   /* the display colour space, as in the ACES configs */
    float xy[8];        /* red, green, blue, white CIE 1931 xy (the EXR chromaticities order) */
    umb_transfer transfer;
    double gamma;       /* UMB_TRANSFER_POWER only */
} umb_display_tag;

/* The entry for a display colour space name, or NULL. */
const umb_display_tag *umb_display_tag_find(const char *colorspace);

/* Writes the PNG chunks that describe t (complete chunks: length, type, data, CRC) into buf and
 * returns their size: sRGB (with the gAMA and cHRM a reader without sRGB support falls back
 * to, as the PNG specification recommends) for the sRGB display, gAMA and cHRM for a pure
 * power. 0 when PNG has no chunk for it (PQ: PNG's cICP, but umbra never writes PQ to 8-bit
 * PNG) or cap is too small. */
size_t umb_display_png_chunks(const umb_display_tag *t, unsigned char *buf, size_t cap);

/* The CRC-32 of PNG chunks (ISO 3309 / ITU-T V.42 polynomial, PNG specification annex D). */
unsigned long umb_png_crc(const unsigned char *p, size_t n, unsigned long crc);

#ifdef __cplusplus
}
#endif

#endif
