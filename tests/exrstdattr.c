/*
 * exrstdattr.c - umbra-exrstdattr FILE: prints OpenEXR's standard sequence attributes, which
 * umb_exr_read reports only by type name, for the end-to-end tests:
 *   framesPerSecond=N/D        (rational)
 *   timeCode=HH:MM:SS:FF       (SMPTE 12M BCD, OpenEXR's ImfTimeCode.h packing)
 * one line each, only those present. Exit 0, or 1 if the file cannot be read.
 */
#include <openexr.h>
#include <stdio.h>

static unsigned bcd(unsigned bits, int lo, int n)
{
    const unsigned v = (bits >> lo) & ((1u << n) - 1u);
    return (v >> 4) * 10 + (v & 15u);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: umbra-exrstdattr FILE\n");
        return 2;
    }
    exr_context_t ctxt;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    if (exr_start_read(&ctxt, argv[1], &init) != EXR_ERR_SUCCESS) {
        fprintf(stderr, "umbra-exrstdattr: %s: cannot read\n", argv[1]);
        return 1;
    }
    exr_attr_rational_t q;
    if (exr_attr_get_rational(ctxt, 0, "framesPerSecond", &q) == EXR_ERR_SUCCESS)
        printf("framesPerSecond=%d/%u\n", q.num, q.denom);
    exr_attr_timecode_t tc;
    if (exr_attr_get_timecode(ctxt, 0, "timeCode", &tc) == EXR_ERR_SUCCESS)
        printf("timeCode=%02u:%02u:%02u:%02u\n", bcd(tc.time_and_flags, 24, 6),
               bcd(tc.time_and_flags, 16, 7), bcd(tc.time_and_flags, 8, 7),
               bcd(tc.time_and_flags, 0, 6));
    exr_finish(&ctxt);
    return 0;
}
