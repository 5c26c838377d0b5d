/*
 * fuzz_scene_text.c - libFuzzer harness: the input is a scene file's text, loaded as
 * umbra-render loads a scene file (umb_scene_load on a path, so the file reading is covered
 * too, NUL bytes included). A refusal must be one printable line; an accepted scene must
 * survive the resolved-YAML round trip.
 */
#include <stddef.h>
#include <stdint.h>

#include "fuzz_common.h"
#include "fuzz_scene_round_trip.h"
#include "scene/scene.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup("scene");
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write(data, size);
    umb_scene scene;
    char err[1024];
    if (umb_scene_load(path, NULL, 0, &scene, err, sizeof err) != 0) {
        fuzz_check_message("a refused scene file", err);
        return 0;
    }
    fuzz_scene_round_trip(&scene);
    umb_scene_free(&scene);
    return 0;
}
