/*
 * legend.h - the colour bar under a false-colour picture: the map from lo to hi, the two
 * numbers at its ends and the channel's name between them; for a class channel (physics.hit)
 * one swatch per code with its name ("0 sky", "1 disk", ...) instead.
 */
#ifndef UMBRA_TONEMAP_LEGEND_H
#define UMBRA_TONEMAP_LEGEND_H

#include <stddef.h>

#include "tonemap/false_colour.h"
#include "tonemap/image.h"

/* Height in pixels of the strip that umb_legend_draw fills. */
#define UMB_LEGEND_HEIGHT 36

extern const float UMB_SHEET_BACKGROUND[3];
extern const float UMB_SHEET_TEXT[3];

/* Formats a range end compactly ("%.4g"). */
void umb_legend_number(char *buf, size_t len, double v);

/* Draws the legend into the strip [x, x+w) x [y, y+UMB_LEGEND_HEIGHT) of p. title may be NULL.
 * Returns 0, or -1 with err set (no font). */
int umb_legend_draw(umb_picture *p, int x, int y, int w, const umb_false_colour_info *info,
                    const char *title, char *err, size_t errlen);

#endif
