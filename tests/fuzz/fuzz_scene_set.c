/*
 * fuzz_scene_set.c - libFuzzer harness: each line of the input is one `--set key=value`
 * argument (at most 64), applied to the defaults as `umbra-render --set ...` does without a
 * scene file. A refusal must be one printable line; an accepted scene must survive the
 * resolved-YAML round trip.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "fuzz_scene_round_trip.h"
#include "scene/scene.h"

#define MAX_SETS 64

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    setenv(UMB_MEMORY_ENV, FUZZ_MEMORY_LIMIT, 0);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* A NUL cannot reach argv; the line ends there, as an argument would. */
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    const char *sets[MAX_SETS];
    int n = 0;
    for (char *p = text; n < MAX_SETS && p < text + size;) {
        char *eol = memchr(p, '\n', (size_t)(text + size - p));
        if (eol)
            *eol = '\0';
        sets[n++] = p;
        if (!eol)
            break;
        p = eol + 1;
    }
    umb_scene scene;
    char err[1024];
    if (umb_scene_load(NULL, sets, n, &scene, err, sizeof err) != 0) {
        fuzz_check_message("a refused --set", err);
    } else {
        fuzz_scene_round_trip(&scene);
        umb_scene_free(&scene);
    }
    free(text);
    return 0;
}
