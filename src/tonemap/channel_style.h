/*
 * channel_style.h - how each of umbra's EXR data channels is best shown in false colour.
 *
 * The look stage knows the EXR only by its channel names and header, never the renderer's
 * code; the channel table's STYLE column (src/aov/aov_table.h) is that knowledge: the default
 * colormap, how the range is chosen, and which pixels carry no value (a redshift exists only
 * where a ray hit the disk, physics.hit == 1). Every channel of the table has a style.
 */
#ifndef UMBRA_TONEMAP_CHANNEL_STYLE_H
#define UMBRA_TONEMAP_CHANNEL_STYLE_H

typedef enum {
    UMB_RANGE_AUTO,        /* min .. max of the valid pixels */
    UMB_RANGE_SYMMETRIC,   /* centre -+ the largest distance from it (diverging maps) */
    UMB_RANGE_FIXED        /* lo .. hi, whatever the data (classes, texture coordinates) */
} umb_range_rule;

typedef struct {
    const char *channel;   /* EXR channel name; NULL in the fallback style */
    const char *colormap;  /* colormap name, "_r" = reversed */
    umb_range_rule rule;
    double a, b;           /* FIXED: lo, hi; SYMMETRIC: a = centre */
    int valid_hit;         /* -1: every pixel has a value; else only where physics.hit == it */
    int zero_is_none;      /* without a physics.hit channel, 0 marks "no value" */
} umb_channel_style;

/* The style of a channel; unknown channels get the fallback style (viridis, auto range). */
const umb_channel_style *umb_channel_style_for(const char *channel);

/* A class channel's names of its codes 0, 1, ... (NULL-ended; physics.hit: sky, disk, horizon,
 * unresolved), shown by its legend instead of a continuous bar; NULL for any other channel. */
const char *const *umb_channel_classes(const char *channel);

/* umbra's data channels in the table's order (for the contact sheet); n is set to the count. */
const char *const *umb_channel_style_order(int *n);

#endif
