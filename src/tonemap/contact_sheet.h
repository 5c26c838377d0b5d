/*
 * contact_sheet.h - one picture with the tone-mapped beauty and every data channel, each in
 * its own captioned cell with its colour bar, on a dark ground.
 */
#ifndef UMBRA_TONEMAP_CONTACT_SHEET_H
#define UMBRA_TONEMAP_CONTACT_SHEET_H

#include <stddef.h>

#include "tonemap/false_colour.h"
#include "tonemap/image.h"

/* The most tiles a sheet holds: the beauty and 63 data channels (a fixed array per tile). */
#define UMB_SHEET_MAX_TILES 64

typedef struct {
    const char *caption;                   /* above the picture */
    const umb_picture *picture;
    const umb_false_colour_info *legend;   /* NULL: no colour bar (the beauty) */
    const char *note;                      /* in the colour bar's place when legend is NULL */
} umb_sheet_tile;

/* Lays the tiles out row by row, at most four to a row, with title on top (may be NULL).
 * Returns 0, or -1 with err set. */
int umb_contact_sheet(const umb_sheet_tile *tiles, int n, const char *title, umb_picture *out,
                      char *err, size_t errlen);

/* The sheet's size for n tiles of at most tw x th pixels (and columns used): what
 * umb_contact_sheet allocates, known before the tiles exist. -1 if it does not fit an int. */
int umb_contact_sheet_size(int n, int tw, int th, int titled, int *cols, int *width,
                           int *height);

#endif
