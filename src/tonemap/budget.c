/* budget.c - the header peek and the peak-memory estimate (see budget.h). */
#include "tonemap/budget.h"

#include <openexr.h>
#include <string.h>

#include "tonemap/contact_sheet.h"
#include "tonemap/legend.h"

/* The peek says nothing: a file it cannot read is reported by the full read. */
static void quiet(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt, (void)code, (void)msg;
}

int umb_exr_header_peek(const char *path, umb_exr_header *h)
{
    memset(h, 0, sizeof *h);
    exr_context_t ctxt = NULL;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet;
    if (exr_start_read(&ctxt, path, &init) != EXR_ERR_SUCCESS) {
        if (ctxt)
            exr_finish(&ctxt);
        return -1;
    }
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chl = NULL;
    int rc = -1;
    if (exr_get_data_window(ctxt, 0, &dw) == EXR_ERR_SUCCESS &&
        exr_get_channels(ctxt, 0, &chl) == EXR_ERR_SUCCESS && chl) {
        const int64_t w = (int64_t)dw.max.x - dw.min.x + 1, ht = (int64_t)dw.max.y - dw.min.y + 1;
        if (w >= 1 && ht >= 1 && w <= INT32_MAX && ht <= INT32_MAX) {
            h->width = (int)w;
            h->height = (int)ht;
            h->nchannels = chl->num_channels;
            for (int c = 0; c < chl->num_channels; c++) {
                const char *n = chl->entries[c].name.str;
                if (strcmp(n, "R") && strcmp(n, "G") && strcmp(n, "B") && strcmp(n, "A"))
                    h->ndata++;
            }
            rc = 0;
        }
    }
    exr_finish(&ctxt);
    return rc;
}

/* Saturating arithmetic: an estimate that overflows is simply "too much". */
static uint64_t add(uint64_t a, uint64_t b)
{
    return a > UINT64_MAX - b ? UINT64_MAX : a + b;
}

static uint64_t mul(uint64_t a, uint64_t b)
{
    return b && a > UINT64_MAX / b ? UINT64_MAX : a * b;
}

/* An RGB float picture of w x h. */
static uint64_t picture(int64_t w, int64_t h)
{
    return mul(mul((uint64_t)w, (uint64_t)h), 3 * sizeof(float));
}

/* The encoded file (reserved whole) and the rows the encoder converts at a time. */
static uint64_t encoded(int64_t w, int64_t h, umb_depth depth)
{
    if (w > INT32_MAX || h > INT32_MAX)
        return UINT64_MAX;
    size_t b = umb_oiio_encoded_bound((int)w, (int)h, 3, depth);
    return b == SIZE_MAX ? UINT64_MAX : add(b, mul(picture(w, 1), 64));
}

uint64_t umb_tonemap_need(umb_run_kind kind, const umb_exr_header *h, int legend,
                          umb_depth depth)
{
    const int64_t w = h->width, ht = h->height;
    /* OCIO's slices and the libraries' small buffers, then every channel of the part as
     * floats, which umb_exr_read keeps for the whole run */
    const uint64_t samples = mul(mul((uint64_t)w, (uint64_t)ht), (uint64_t)h->nchannels);
    uint64_t need = add((uint64_t)32 << 20, mul(samples, sizeof(float)));
    switch (kind) {
    case UMB_RUN_BEAUTY:
        need = add(need, add(picture(w, ht), encoded(w, ht, depth)));
        break;
    case UMB_RUN_AOV: {
        /* with a legend, the picture and the taller copy exist together for a moment */
        const int64_t h2 = legend ? ht + UMB_LEGEND_HEIGHT : ht;
        need = add(need, add(legend ? add(picture(w, ht), picture(w, h2)) : picture(w, ht),
                             encoded(w, h2, depth)));
        break;
    }
    case UMB_RUN_SHEET: {
        const int data = UMB_SHEET_MAX_TILES - 1;
        const int tiles = 1 + (h->ndata < data ? h->ndata : data);
        int cols, sw, sh;
        if (umb_contact_sheet_size(tiles, (int)w, (int)ht, 1, &cols, &sw, &sh) != 0)
            return UINT64_MAX;
        need = add(need, add(mul(picture(w, ht), (uint64_t)tiles),
                             add(picture(sw, sh), encoded(sw, sh, depth))));
        break;
    }
    }
    return need;
}
