/*
 * false_colour.h - a data channel as a picture: value -> colormap colour, no colour transform.
 *
 * The colormaps' values are sRGB-encoded, so the picture is written tagged "sRGB - Display".
 * Pixels that carry no value (see channel_style.h) and non-finite values get UMB_NO_VALUE_RGB.
 */
#ifndef UMBRA_TONEMAP_FALSE_COLOUR_H
#define UMBRA_TONEMAP_FALSE_COLOUR_H

#include <stddef.h>

#include "tonemap/channel_style.h"
#include "tonemap/colormap.h"
#include "tonemap/image.h"

/* A dark neutral grey: apart from every colormap entry, and quiet next to the data. */
extern const float UMB_NO_VALUE_RGB[3];

typedef struct {
    const umb_colormap *cmap;
    int reversed;
    char cmap_name[32];        /* as it should be quoted: "coolwarm_r" */
    double lo, hi;             /* the values drawn at the map's two ends */
    size_t valid;              /* pixels with a finite value */
    char no_value[64];         /* which pixels carry no value, "" if all do */
    const char *const *classes; /* a class channel's code names (umb_channel_classes), or NULL */
} umb_false_colour_info;

/* Chooses the colormap and range: colormap NULL = the style's; range NULL = the style's rule
 * over the valid pixels. hit is the physics.hit channel or NULL. Returns 0, or -1 with err set
 * for an unknown colormap. */
int umb_false_colour_plan(const float *data, const float *hit, size_t n,
                          const umb_channel_style *style, const char *colormap,
                          const double *range, umb_false_colour_info *info, char *err,
                          size_t errlen);

/* Draws the picture (allocated here, width x height) as planned. Returns 0, or -1 if out of
 * memory. */
int umb_false_colour_draw(const float *data, const float *hit, int width, int height,
                          const umb_channel_style *style, const umb_false_colour_info *info,
                          umb_picture *out);

/* The colour of value v under info (v must be finite). */
void umb_false_colour_of(const umb_false_colour_info *info, double v, float rgb[3]);

#endif
