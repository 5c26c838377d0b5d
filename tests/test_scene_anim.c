/*
 * test_scene_anim.c - keyframed scene keys (docs/scene.md, Animation): the values a loaded scene
 * holds at animation.time and after umb_scene_at_time, the list of animated keys, the resolved
 * YAML that loads again, and every refusal with its one-line message (file:line of the key).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "scene/scene.h"

#define NOSETS NULL, 0

static int load(const char *text, const char *const *sets, int nsets, umb_scene *s)
{
    char err[2048];
    if (umb_scene_load_string(text, "x.yaml", sets, nsets, s, err, sizeof err)) {
        fprintf(stderr, "unexpected refusal: %s\n", err);
        check_failures++;
        return -1;
    }
    return 0;
}

/* The load must fail with exactly msg. */
static void refused(int line, const char *text, const char *set, const char *msg)
{
    umb_scene s;
    char err[2048];
    const char *sets[1] = {set};
    if (!umb_scene_load_string(text, "x.yaml", sets, set ? 1 : 0, &s, err, sizeof err)) {
        fprintf(stderr, "%s:%d: accepted, expected \"%s\"\n", __FILE__, line, msg);
        check_failures++;
        umb_scene_free(&s);
        return;
    }
    if (strcmp(err, msg)) {
        fprintf(stderr, "%s:%d: err is \"%s\", expected \"%s\"\n", __FILE__, line, err, msg);
        check_failures++;
    }
}

static void test_values(void)
{
    umb_scene s;
    const char *text = "camera:\n"
                       "  inclination: {keys: [[0, 60], [4.5, 85], [9, 60]], interpolation: smooth}\n"
                       "  azimuth:\n"
                       "    keys:\n"
                       "      - [0, 0]\n"
                       "      - [8, 360]\n"
                       "animation: {time: 2}\n";
    if (load(text, NOSETS, &s))
        return;
    CHECK_NEAR(s.camera.azimuth, 90.0, 1e-12);           /* linear: 2/8 of 360 */
    /* smooth, segment 0 at s = 2/4.5 with tangents 0, 0: 60 + 25 (3 s^2 - 2 s^3) */
    const double u = 2.0 / 4.5;
    CHECK_NEAR(s.camera.inclination, 60.0 + 25.0 * (3 * u * u - 2 * u * u * u), 1e-12);
    CHECK(umb_scene_anim_count(&s) == 2);
    double v;
    CHECK(!strcmp(umb_scene_anim_key(&s, 0, &v), "camera.inclination"));
    CHECK(!strcmp(umb_scene_anim_key(&s, 1, &v), "camera.azimuth") && v == s.camera.azimuth);
    CHECK(umb_scene_is_animated(&s, "camera.azimuth") && !umb_scene_is_animated(&s, "camera.fov"));
    umb_scene_at_time(&s, 4.5);
    CHECK(s.camera.inclination == 85.0 && s.animation.time == 4.5);
    umb_scene_at_time(&s, 100.0);                        /* held after the last key */
    CHECK(s.camera.inclination == 60.0 && s.camera.azimuth == 360.0);
    umb_scene_at_time(&s, -3.0);                         /* and before the first */
    CHECK(s.camera.inclination == 60.0 && s.camera.azimuth == 0.0);
    /* the resolved YAML keeps the curves, and loads to the same text */
    umb_scene_at_time(&s, 2.0);
    char *yaml = umb_scene_to_yaml(&s);
    CHECK(yaml && strstr(yaml, "inclination: {keys: [[0, 60], [4.5, 85], [9, 60]], "
                               "interpolation: smooth}"));
    umb_scene again;
    if (yaml && !load(yaml, NOSETS, &again)) {
        char *yaml2 = umb_scene_to_yaml(&again);
        CHECK(yaml2 && !strcmp(yaml, yaml2));
        CHECK(again.camera.azimuth == s.camera.azimuth);
        free(yaml2);
        umb_scene_free(&again);
    }
    free(yaml);
    umb_scene_free(&s);

    /* --set takes the flow syntax; a word-or-float key takes keys for its number */
    const char *sets[] = {"disk.inner={keys: [[0, 6], [1, 8]]}", "animation.time=0.5"};
    if (!load("disk: {outer: 20}\n", sets, 2, &s)) {
        CHECK(!s.disk.inner_is_isco && s.disk.inner == 7.0);
        umb_scene_free(&s);
    }
    /* keys on a range edge: the monotone cubic stays inside (Catmull-Rom would not) */
    if (!load("camera: {inclination: {keys: [[0, 0], [1, 0], [2, 180], [3, 180]], "
              "interpolation: smooth}}\n", NOSETS, &s))
        umb_scene_free(&s);
    /* an animated spin moves the ISCO with it */
    if (!load("spacetime: {spin: {keys: [[0, 0], [1, 0.9]]}}\n", NOSETS, &s)) {
        const double r0 = s.disk.inner;
        umb_scene_at_time(&s, 1.0);
        CHECK_NEAR(r0, 6.0, 1e-12);
        CHECK(s.disk.inner < 3.0 && s.spacetime.spin == 0.9);
        umb_scene_free(&s);
    }
}

static void test_refusals(void)
{
    refused(__LINE__, "camera:\n  fov: 40\n  inclination: {keys: [[0, 60], [2, 190]]}\n", NULL,
            "x.yaml:3: camera.inclination.keys[1]: the curve reaches 190 at t = 2 s (allowed: 0 "
            "to 180 degrees)");
    refused(__LINE__, "camera:\n  inclination:\n    keys:\n      - [0, 60]\n      - [2, 50]\n"
            "      - [1, 70]\n", NULL,
            "x.yaml:6: camera.inclination.keys[2]: time 1 is not after the previous key's 2 "
            "(allowed: strictly increasing times)");
    refused(__LINE__, "camera:\n  fov: {keys: []}\n", NULL,
            "x.yaml:2: camera.fov.keys: an empty list is not a list of keys (allowed: at least "
            "one [time_s, value] pair, times increasing)");
    refused(__LINE__, "camera:\n  fov: {keys: 40}\n", NULL,
            "x.yaml:2: camera.fov.keys: '40' is not a list of keys (allowed: at least one "
            "[time_s, value] pair, times increasing)");
    refused(__LINE__, "camera:\n  fov: {keys: [[0, 40, 1]]}\n", NULL,
            "x.yaml:2: camera.fov.keys[0]: a list without 2 items is not a [time_s, value] pair");
    refused(__LINE__, "camera:\n  fov: {keys: [40]}\n", NULL,
            "x.yaml:2: camera.fov.keys[0]: '40' is not a [time_s, value] pair");
    refused(__LINE__, "camera:\n  fov: {keys: [[0, wide]]}\n", NULL,
            "x.yaml:2: camera.fov.keys[0]: value 'wide' is not a finite number (allowed: "
            "[time_s, value] pairs of numbers)");
    refused(__LINE__, "camera:\n  fov: {keys: [[0, 40]], interpolation: cubic}\n", NULL,
            "x.yaml:2: camera.fov.interpolation: 'cubic' is not allowed (allowed: linear, "
            "smooth)");
    refused(__LINE__, "camera:\n  fov: {keys: [[0, 40]], speed: 2}\n", NULL,
            "x.yaml:2: camera.fov: unknown keyframe entry 'speed' (allowed: keys, "
            "interpolation)");
    refused(__LINE__, "camera:\n  model: {keys: [[0, 1]]}\n", NULL,
            "x.yaml:2: camera.model cannot be keyframed: it is an enum, and only float keys "
            "take {keys: ...} (allowed: pinhole, distant)");
    refused(__LINE__, "image:\n  width: {keys: [[0, 64]]}\n", NULL,
            "x.yaml:2: image.width cannot be keyframed: it is an int, and only float keys take "
            "{keys: ...} (allowed: 1 to 65536 pixels)");
    refused(__LINE__, NULL, "animation.fps={keys: [[0, 24]]}",
            "--set animation.fps={keys: [[0, 24]]}: animation.fps cannot be keyframed: it maps "
            "frames to scene time (allowed: a number)");
    /* cross-key checks hold at every time: the distance a curve reaches, the horizon */
    refused(__LINE__, "camera:\n  distance: {keys: [[0, 30], [1, 1.5]]}\n", NULL,
            "x.yaml:2: camera.distance: 1.5 (a value its keyframes reach) is out of range "
            "(allowed: > 2 M, outside the horizon, and <= 1e12 M)");
    refused(__LINE__, "camera:\n  model: distant\n  yaw: {keys: [[0, 0], [1, 10]]}\n", NULL,
            "x.yaml:3: camera.yaw: 10 (a value its keyframes reach) needs camera.model pinhole "
            "(allowed with distant: 0; a distant camera always looks along its line of sight "
            "to the hole)");
    refused(__LINE__, "disk:\n  thickness: {keys: [[0, 0], [1, 0.5]]}\n", NULL,
            "x.yaml:2: disk.thickness: 0 (a value its keyframes reach) is out of range "
            "(allowed: 0, or 2e-11 M = 1e-12 x disk.outer 20 to 100 M; a thinner slab is below "
            "the rounding of the ray's height)");
    refused(__LINE__, "disk:\n  inner: 4\n  outer: {keys: [[0, 30], [1, 3]]}\n", NULL,
            "x.yaml:3: disk.outer (3 (a value its keyframes reach)) must be greater than "
            "disk.inner (4)");
}

int main(void)
{
    test_values();
    test_refusals();
    CHECK_DONE();
}
