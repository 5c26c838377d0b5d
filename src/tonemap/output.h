/*
 * output.h - writing the display picture: format and bit depth from the file name, encoded in
 * memory by OpenImageIO, written (every write and the close checked) to io/outfile's hidden
 * exclusive temporary beside the target and renamed into place only when complete.
 */
#ifndef UMBRA_TONEMAP_OUTPUT_H
#define UMBRA_TONEMAP_OUTPUT_H

#include <stddef.h>

#include "tonemap/bridge.h"
#include "tonemap/image.h"

/* The depth for path's extension: .png/.jpg/.jpeg 8-bit, .tif/.tiff 16-bit, .exr half.
 * Returns 0, or -1 for any other extension. */
int umb_output_depth(const char *path, umb_depth *depth);

/* Writes p to path with its colour-space tag and metadata. On failure (a full disk included) no
 * file is left at path (an existing one is untouched) nor under the temporary name; err holds
 * one line. The path should have passed umb_output_check before the run's work began. */
int umb_output_write(const char *path, const umb_picture *p, const char *colorspace,
                     const umb_meta *meta, int nmeta, char *err, size_t errlen);

#endif
