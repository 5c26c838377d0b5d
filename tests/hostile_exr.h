/*
 * hostile_exr.h - writing crafted OpenEXR files byte by byte, for the tests of the reader's
 * refusals: the header says what the test needs (a data window, channels, a compression), the
 * offset table is complete, and every chunk is a few garbage bytes. A reader that trusts the
 * header allocates and decodes what it says; one that checks it refuses before either.
 */
#ifndef UMBRA_HOSTILE_EXR_H
#define UMBRA_HOSTILE_EXR_H

#include <stddef.h>

/* Compression codes as stored in the file. */
enum { HOSTILE_NONE = 0, HOSTILE_RLE = 1, HOSTILE_ZIPS = 2, HOSTILE_ZIP = 3, HOSTILE_PIZ = 4 };

typedef struct {
    const char *name;
    int type;                  /* 0 uint, 1 half, 2 float */
    int x_sampling, y_sampling;
} hostile_channel;

typedef struct {
    long long width, height;   /* data window (x_min, 0) - (x_min + width - 1, height - 1) */
    int x_min;
    int compression;
    const hostile_channel *channels;
    int nchannels;
    int chlist_size;           /* the channel list's stated size; 0 for the true one */
    long long chunks_written;  /* offsets and chunks written, if fewer than the file needs */
    /* One more attribute written as given (NULL for none): for the library's own messages. */
    const char *extra_name, *extra_type;
    const void *extra_value;
    int extra_size;
} hostile_spec;

/* Writes the file; 0 on success, -1 (errno set) otherwise. */
int hostile_exr_write(const char *path, const hostile_spec *spec);

/* The crafted files of the tests by name: "wide" (536870913 x 2, ZIP, half R G B: the 4 * width
 * line stride wraps int32), "big" (16384 x 8192, ZIP, half R G B: 1.5 GiB as floats), "escape"
 * (64 x 32 with a subsampled channel named "\x1b]0;PWNED\x07"), "escape-lib" (the same with the
 * channel list cut short inside that channel: the library's own message quotes the name).
 * 0, or -1 for an unknown name. */
int hostile_exr_preset(const char *name, const char *path);

#endif
