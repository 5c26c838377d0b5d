/*
 * fuzz_exr_read.c - libFuzzer harness: the input is an OpenEXR file, read as sky maps, plates
 * and umbra-tonemap's inputs are read (umb_exr_count_parts, then umb_exr_read of each part, at
 * most 8). A refusal must be one printable line; an accepted part must hold what it says
 * (every channel's width*height floats are read here, so a short buffer is an ASan finding).
 */
#include <stddef.h>
#include <stdint.h>

#include "fuzz_common.h"
#include "io/exr.h"

#define MAX_PARTS 8

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup("exr");
    return 0;
}

static void check_image(const umb_exr_image *img)
{
    if (img->width < 1 || img->height < 1 || img->nchannels < 0 || img->nattrs < 0 ||
        (img->nchannels > 0 && !img->channels) || (img->nattrs > 0 && !img->attrs)) {
        fprintf(stderr, "fuzz: an accepted part is inconsistent: %dx%d, %d channels, %d "
                "attributes\n", img->width, img->height, img->nchannels, img->nattrs);
        abort();
    }
    const size_t n = (size_t)img->width * (size_t)img->height;
    volatile float sink = 0.0f;
    for (int c = 0; c < img->nchannels; c++) {
        const umb_exr_read_channel *ch = &img->channels[c];
        if (!ch->name || !ch->data) {
            fprintf(stderr, "fuzz: channel %d of an accepted part has no %s\n", c,
                    ch->name ? "data" : "name");
            abort();
        }
        /* Every value, first and last included: reads past a short buffer trap in ASan. */
        float s = 0.0f;
        for (size_t i = 0; i < n; i++)
            s += ch->data[i];
        sink += s;
        if (umb_exr_find_channel(img, ch->name) == NULL) {
            fprintf(stderr, "fuzz: channel %d is not found by its own name\n", c);
            abort();
        }
    }
    for (int a = 0; a < img->nattrs; a++) {
        const umb_exr_read_attr *at = &img->attrs[a];
        if (!at->name || (at->type == UMB_EXR_ATTR_STRING && !at->s)) {
            fprintf(stderr, "fuzz: attribute %d of an accepted part lacks its %s\n", a,
                    at->name ? "text" : "name");
            abort();
        }
        sink += (float)strlen(at->name) + (at->s ? (float)strlen(at->s) : 0.0f);
        (void)umb_exr_find_attr(img, at->name);
    }
    (void)sink;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write(data, size);
    char err[1024];
    int parts = umb_exr_count_parts(path, err, sizeof err);
    if (parts < 0) {
        fuzz_check_message("an unreadable EXR", err);
        return 0;
    }
    for (int p = 0; p < parts && p < MAX_PARTS; p++) {
        umb_exr_image img;
        if (umb_exr_read(path, p, &img, err, sizeof err) != 0) {
            fuzz_check_message("a refused EXR part", err);
            continue;
        }
        check_image(&img);
        umb_exr_image_free(&img);
    }
    return 0;
}
