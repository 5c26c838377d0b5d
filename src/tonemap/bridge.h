/*
 * bridge.h - the C interface to OpenColorIO and OpenImageIO (both C++ only).
 *
 * bridge.cpp is the project's only C++ file: every function here catches every exception and
 * reports failure as a non-zero return with a one-line message in err. Everything else of the
 * look stage (reading the EXR, colormaps, layout) is C on plain float buffers.
 * Pixel buffers are interleaved, row-major, row 0 at the top, nch floats per pixel.
 */
#ifndef UMBRA_TONEMAP_BRIDGE_H
#define UMBRA_TONEMAP_BRIDGE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A display/view request. Names may be OCIO aliases or roles where OCIO accepts them. */
typedef struct {
    const char *config;   /* path of the .ocio file */
    const char *from;     /* the pixels' colour space */
    const char *display;
    const char *view;
    const char *look;     /* NULL or "": the view's own looks (none in umbra's config) */
    double exposure;      /* stops, applied in the scene_linear role before the view */
    const char *subject;  /* the file the pixels came from, for messages (NULL: none) */
} umb_ocio_request;

typedef struct {
    char colorspace[128]; /* the colour space the pixels end up in, for oiio:ColorSpace */
    int hdr;              /* 1 if that space's encoding is hdr-video (PQ, HLG) */
    int data;             /* 1 if it is a data space (the Raw view): no transform applied */
} umb_ocio_result;

/* Checks the request against the config and fills res, without touching pixels. Unknown
 * displays, views, looks and colour spaces are errors whose message lists the valid names. */
int umb_ocio_check(const umb_ocio_request *rq, umb_ocio_result *res, char *err, size_t errlen);

/* Applies the request in place to npixels RGB triples spaced stride floats apart (3 or 4). */
int umb_ocio_apply(const umb_ocio_request *rq, float *px, size_t npixels, int stride,
                   umb_ocio_result *res, char *err, size_t errlen);

typedef enum { UMB_DEPTH_UINT8, UMB_DEPTH_UINT16, UMB_DEPTH_HALF } umb_depth;

typedef struct {
    const char *name;
    const char *value;
} umb_meta;

/* An encoded image file in memory (opaque: its bytes are a C++ vector). */
typedef struct umb_encoded umb_encoded;

/* Encodes a float image in memory, in the format that format_path's extension names; nothing
 * is written to disk (the caller writes the bytes to a file it holds open). Floats are converted
 * to depth by OpenImageIO (round to nearest, clamped for integer types). Allocation failure is
 * reported, like any other, as -1 with a line naming format_path and the size. */
int umb_oiio_encode(const char *format_path, const float *px, int width, int height, int nch,
                    umb_depth depth, const char *colorspace, const umb_meta *meta, int nmeta,
                    umb_encoded **result, char *err, size_t errlen);
const unsigned char *umb_encoded_data(const umb_encoded *e);
size_t umb_encoded_size(const umb_encoded *e);
void umb_encoded_free(umb_encoded *e);

/* The bytes umb_oiio_encode reserves for such an image (SIZE_MAX if it cannot be counted):
 * the raw samples plus what compression of noise and the headers may add. */
size_t umb_oiio_encoded_bound(int width, int height, int nch, umb_depth depth);

/* 1 if OpenImageIO can write files with this name's extension. */
int umb_oiio_can_write(const char *path);

/* Draws text with its baseline's left end at (x, y) on an RGB float image (nch = 3), in the
 * TrueType font `font` (a name OpenImageIO finds in the system font folders, or a path). */
int umb_oiio_text(float *px, int width, int height, int x, int y, int size, const char *font,
                  const char *text, const float rgb[3], char *err, size_t errlen);

/* Width in pixels and height above the baseline of text in that font and size. */
int umb_oiio_text_size(const char *text, int size, const char *font, int *width, int *ascent,
                       char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
