/*
 * budget.h - the memory a umbra-tonemap run holds at its peak, known from the input's header
 * before anything large is allocated.
 *
 * A crafted EXR of a few hundred kilobytes can declare a data window of gigapixels; the run
 * then needs gigabytes (every channel as floats, the display pictures, the encoded file). It is
 * refused up front with the file and the size in the message (umb_memory_check), rather than
 * ending in an allocation failure half-way or in the kernel's OOM killer.
 */
#ifndef UMBRA_TONEMAP_BUDGET_H
#define UMBRA_TONEMAP_BUDGET_H

#include <stdint.h>

#include "tonemap/bridge.h"

typedef struct {
    int width, height;   /* part 0's data window */
    int nchannels;       /* all channels (the reader keeps every one as floats) */
    int ndata;           /* channels other than R, G, B and A */
} umb_exr_header;

/* Reads part 0's header only. -1 when it cannot be read (the full read then says why). */
int umb_exr_header_peek(const char *path, umb_exr_header *h);

typedef enum { UMB_RUN_BEAUTY, UMB_RUN_AOV, UMB_RUN_SHEET } umb_run_kind;

/* Peak bytes of a run on such a file (UINT64_MAX when it does not fit in 64 bits): the read
 * channels, the pictures alive at once, and the encoded output with the encoder's rows. */
uint64_t umb_tonemap_need(umb_run_kind kind, const umb_exr_header *h, int legend,
                          umb_depth depth);

#endif
