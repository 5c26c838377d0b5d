/* output.c - writing the display picture through io/outfile (see output.h). */
#include "tonemap/output.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "io/outfile.h"

int umb_output_depth(const char *path, umb_depth *depth)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return -1;
    dot++;
    if (!strcasecmp(dot, "png") || !strcasecmp(dot, "jpg") || !strcasecmp(dot, "jpeg"))
        *depth = UMB_DEPTH_UINT8;
    else if (!strcasecmp(dot, "tif") || !strcasecmp(dot, "tiff"))
        *depth = UMB_DEPTH_UINT16;
    else if (!strcasecmp(dot, "exr"))
        *depth = UMB_DEPTH_HALF;
    else
        return -1;
    return 0;
}

int umb_output_write(const char *path, const umb_picture *p, const char *colorspace,
                     const umb_meta *meta, int nmeta, char *err, size_t errlen)
{
    umb_depth depth;
    if (umb_output_depth(path, &depth) != 0) {
        snprintf(err, errlen, "%s: unknown output format (use .png, .jpg, .tif or .exr)", path);
        return -1;
    }
    /* The temporary is claimed before the (long) encoding, so that the directory is proven
     * writable first; the signal handlers remove it from then on. */
    umb_outfile f;
    if (umb_outfile_open(&f, path, err, errlen) != 0)
        return -1;
    umb_encoded *enc = NULL;
    int rc = umb_oiio_encode(path, p->px, p->width, p->height, 3, depth, colorspace, meta, nmeta,
                             &enc, err, errlen);
    if (rc == 0)
        rc = umb_outfile_write(&f, umb_encoded_data(enc), umb_encoded_size(enc), err, errlen);
    umb_encoded_free(enc);
    if (rc == 0)
        rc = umb_outfile_finish(&f, err, errlen);
    umb_outfile *const files[1] = {&f};
    if (rc == 0)
        rc = umb_outfile_publish(files, 1, err, errlen);
    umb_outfile_discard(&f);
    return rc;
}
