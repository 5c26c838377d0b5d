/* hostile_exr.c - see hostile_exr.h. */
#include "hostile_exr.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    unsigned char *p;
    size_t len, cap;
    int failed;
} buf;

static void put(buf *b, const void *data, size_t n)
{
    if (b->failed)
        return;
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n)
            cap *= 2;
        unsigned char *q = realloc(b->p, cap);
        if (!q) {
            b->failed = 1;
            return;
        }
        b->p = q, b->cap = cap;
    }
    memcpy(b->p + b->len, data, n);
    b->len += n;
}

static void put_u8(buf *b, unsigned v) { unsigned char c = (unsigned char)v; put(b, &c, 1); }

static void put_i32(buf *b, int64_t v)
{
    const uint32_t u = (uint32_t)v;
    const unsigned char c[4] = {u & 255, (u >> 8) & 255, (u >> 16) & 255, u >> 24};
    put(b, c, 4);
}

static void put_u64(buf *b, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        put_u8(b, (unsigned)(v >> (8 * i)) & 255);
}

static void put_f32(buf *b, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    put_i32(b, u);
}

static void put_str(buf *b, const char *s) { put(b, s, strlen(s) + 1); }

/* An attribute's name, type and size; the caller writes the value. */
static void attr(buf *b, const char *name, const char *type, int size)
{
    put_str(b, name);
    put_str(b, type);
    put_i32(b, size);
}

static void box(buf *b, const char *name, int64_t x0, int64_t w, int64_t h)
{
    attr(b, name, "box2i", 16);
    put_i32(b, x0), put_i32(b, 0), put_i32(b, x0 + w - 1), put_i32(b, h - 1);
}

static int lines_per_chunk(int compression)
{
    switch (compression) {
    case HOSTILE_ZIP: return 16;
    case HOSTILE_PIZ: return 32;
    default: return 1;
    }
}

int hostile_exr_write(const char *path, const hostile_spec *s)
{
    buf b = {0};
    static const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
    put(&b, magic, 4);
    put_i32(&b, 2);   /* version 2, single-part scanline */

    int chsize = 1;
    for (int c = 0; c < s->nchannels; c++)
        chsize += (int)strlen(s->channels[c].name) + 1 + 16;
    attr(&b, "channels", "chlist", s->chlist_size ? s->chlist_size : chsize);
    for (int c = 0; c < s->nchannels; c++) {
        const hostile_channel *ch = &s->channels[c];
        put_str(&b, ch->name);
        put_i32(&b, ch->type);
        put_u8(&b, 0), put_u8(&b, 0), put_u8(&b, 0), put_u8(&b, 0);   /* pLinear, reserved */
        put_i32(&b, ch->x_sampling), put_i32(&b, ch->y_sampling);
    }
    put_u8(&b, 0);
    attr(&b, "compression", "compression", 1);
    put_u8(&b, (unsigned)s->compression);
    box(&b, "dataWindow", s->x_min, s->width, s->height);
    box(&b, "displayWindow", 0, 64, 32);   /* any sane one: the data window is what counts */
    attr(&b, "lineOrder", "lineOrder", 1);
    put_u8(&b, 0);
    attr(&b, "pixelAspectRatio", "float", 4);
    put_f32(&b, 1.0f);
    attr(&b, "screenWindowCenter", "v2f", 8);
    put_f32(&b, 0.0f), put_f32(&b, 0.0f);
    attr(&b, "screenWindowWidth", "float", 4);
    put_f32(&b, 1.0f);
    if (s->extra_name) {
        attr(&b, s->extra_name, s->extra_type, s->extra_size);
        put(&b, s->extra_value, s->extra_value ? (size_t)s->extra_size : 0);
    }
    put_u8(&b, 0);   /* end of header */

    /* The offset table, then per chunk its first line, a size and that many garbage bytes. */
    const int lpc = lines_per_chunk(s->compression);
    int64_t chunks = s->height > 0 ? (s->height + lpc - 1) / lpc : 0;
    if (s->chunks_written > 0 && s->chunks_written < chunks)
        chunks = s->chunks_written;
    static const unsigned char garbage[8] = {0xde, 0xad, 0xbe, 0xef, 0x00, 0xff, 0x55, 0xaa};
    const uint64_t first = (uint64_t)b.len + 8u * (uint64_t)chunks;
    for (int64_t i = 0; i < chunks; i++)
        put_u64(&b, first + (uint64_t)i * (8 + sizeof garbage));
    for (int64_t i = 0; i < chunks; i++) {
        put_i32(&b, i * lpc);
        put_i32(&b, sizeof garbage);
        put(&b, garbage, sizeof garbage);
    }
    if (b.failed) {
        free(b.p);
        errno = ENOMEM;
        return -1;
    }
    FILE *f = fopen(path, "wb");
    int rc = f && fwrite(b.p, 1, b.len, f) == b.len ? 0 : -1;
    if (f && fclose(f) != 0)
        rc = -1;
    free(b.p);
    return rc;
}

int hostile_exr_preset(const char *name, const char *path)
{
    static const hostile_channel rgb[3] = {{"B", 1, 1, 1}, {"G", 1, 1, 1}, {"R", 1, 1, 1}};
    static const hostile_channel esc[4] = {
        {"\x1b]0;PWNED\x07", 1, 2, 2}, {"B", 1, 1, 1}, {"G", 1, 1, 1}, {"R", 1, 1, 1}};
    hostile_spec s = {0};
    s.compression = HOSTILE_ZIP;
    s.channels = rgb;
    s.nchannels = 3;
    if (strcmp(name, "wide") == 0) {
        s.width = 536870913, s.height = 2;
    } else if (strcmp(name, "big") == 0) {
        s.width = 16384, s.height = 8192;
    } else if (strcmp(name, "escape") == 0) {
        s.width = 64, s.height = 32, s.channels = esc, s.nchannels = 4;
    } else if (strcmp(name, "escape-lib") == 0) {
        s.width = 64, s.height = 32, s.channels = esc, s.nchannels = 4;
        s.chlist_size = 14;   /* ends inside the first channel's pixel type */
    } else {
        errno = EINVAL;
        return -1;
    }
    return hostile_exr_write(path, &s);
}
