/* umbra-hostile-exr NAME OUT.exr - writes one of the crafted EXR files of hostile_exr.h (for the
 * end-to-end tests of the programs' refusals). */
#include "hostile_exr.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: umbra-hostile-exr wide|big|escape|escape-lib OUT.exr\n");
        return 2;
    }
    if (hostile_exr_preset(argv[1], argv[2]) != 0) {
        fprintf(stderr, "umbra-hostile-exr: %s: %s\n", argv[2],
                errno == EINVAL ? "unknown preset (wide, big, escape or escape-lib)" : strerror(errno));
        return 1;
    }
    return 0;
}
