/*
 * fuzz_scene_round_trip.h - the property both scene harnesses check on an accepted scene: its
 * resolved YAML (what `umbra-render --dump` prints and every EXR carries) loads again, to the
 * same resolved YAML.
 */
#ifndef UMBRA_FUZZ_SCENE_ROUND_TRIP_H
#define UMBRA_FUZZ_SCENE_ROUND_TRIP_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene.h"

static inline void fuzz_scene_round_trip(const umb_scene *scene)
{
    char *yaml = umb_scene_to_yaml(scene);
    if (!yaml)
        return; /* out of memory */
    umb_scene again;
    char err[1024];
    if (umb_scene_load_string(yaml, "resolved", NULL, 0, &again, err, sizeof err) != 0) {
        fprintf(stderr, "fuzz: an accepted scene's resolved YAML is refused: %s\n--- YAML:\n%s",
                err, yaml);
        abort();
    }
    char *yaml2 = umb_scene_to_yaml(&again);
    if (yaml2 && strcmp(yaml, yaml2) != 0) {
        fprintf(stderr, "fuzz: the resolved YAML changes when loaded again\n--- first:\n%s"
                "--- second:\n%s", yaml, yaml2);
        abort();
    }
    free(yaml2);
    umb_scene_free(&again);
    free(yaml);
}

#endif
