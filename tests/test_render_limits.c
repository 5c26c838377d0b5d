/* test_render_limits.c - the render's memory is estimated and checked before anything is
 * allocated (io/memory.h), and the error estimate's reference work is bounded (an estimate
 * whose reference rays ran out of their step budget says it is incomplete). */
#include "io/memory.h"
#include "render/render.h"
#include "scene/scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"


#define CHECK_HAS(msg, needle)                                                                 \
    do {                                                                                       \
        if (!strstr(msg, needle)) {                                                            \
            fprintf(stderr, "%s:%d: message lacks \"%s\": %s\n", __FILE__, __LINE__, needle,   \
                    msg);                                                                      \
            check_failures++;                                                                  \
        }                                                                                      \
    } while (0)

static const char *SMALL = "camera: {distance: 40, fov: 45, inclination: 80}\n"
                           "image: {width: 8, height: 8}\n"
                           "disk: {outer: 20, temperature: 8000}\n";

static int load(const char *const *sets, int nsets, umb_scene *sc)
{
    char err[1024];
    if (umb_scene_load_string(SMALL, "small", sets, nsets, sc, err, sizeof err)) {
        fprintf(stderr, "scene refused: %s\n", err);
        check_failures++;
        return -1;
    }
    return 0;
}

/* umb_render must refuse sc before allocating: -1, one line with every needle, no buffer. */
static void expect_refused(const umb_scene *sc, const char *n1, const char *n2)
{
    umb_image img;
    char err[1024] = "";
    const clock_t t0 = clock();
    const int rc = umb_render(sc, 1, &img, NULL, NULL, err, sizeof err);
    const double dt = (double)(clock() - t0) / CLOCKS_PER_SEC;
    CHECK(rc != 0);
    if (rc == 0) {
        umb_image_free(&img);
        return;
    }
    CHECK(dt < 1.0);
    CHECK(!strchr(err, '\n'));
    CHECK(img.rgba[0] == NULL && img.aov[0] == NULL && img.spectral == NULL);
    CHECK_HAS(err, n1);
    CHECK_HAS(err, n2);
    CHECK_HAS(err, "UMBRA_MEMORY_LIMIT");
    printf("refused in %.3f s: %s\n", dt, err);
}

/* The estimate counts every buffer sized by the image, exactly, and cannot wrap. */
static void test_estimate(void)
{
    umb_scene sc;
    if (load((const char *const[]){"output.aovs=[]"}, 1, &sc))
        return;
    /* RGBA planes, plus 2 x 32 scanlines of the EXR writer's chunks */
    CHECK(umb_render_bytes(&sc) == 8 * 8 * 4 * 4 + 8 * 32 * 2 * 4 * 4);
    sc.image.width = sc.image.height = 65536;
    sc.output.spectral.bins = 1000;
    const size_t npix = (size_t)65536 * 65536;
    const size_t want = npix * 1004 * 4 + 1000 * 3 * 8 + (size_t)65536 * 32 * 2 * 1004 * 4;
    if (sizeof(size_t) >= 8)
        CHECK(umb_render_bytes(&sc) == want);
    else
        CHECK(umb_render_bytes(&sc) == SIZE_MAX); /* does not fit: refused, never wrapped */
    umb_scene_free(&sc);

    if (load(NULL, 0, &sc))
        return;
    /* all AOVs: the estimate's differences too */
    CHECK(umb_render_bytes(&sc) > (size_t)8 * 8 * 4 * 15);
    umb_scene_free(&sc);
}

/* image.width=65536 image.height=65536 (240 GiB) is refused at once, naming the keys and the
 * size, under the default limit (what the machine has) and under an explicit one. */
static void test_huge_image_refused(void)
{
    umb_scene sc;
    if (load((const char *const[]){"image.width=65536", "image.height=65536"}, 2, &sc))
        return;
    unsetenv(UMB_MEMORY_ENV);
    if (umb_memory_limit() < umb_render_bytes(&sc))
        expect_refused(&sc, "image.width x image.height = 65536 x 65536", "240 GiB");
    setenv(UMB_MEMORY_ENV, "64G", 1);
    expect_refused(&sc, "image.width x image.height = 65536 x 65536: the render", "240 GiB");
    unsetenv(UMB_MEMORY_ENV);
    umb_scene_free(&sc);

    if (load((const char *const[]){"image.width=65536", "image.height=65536",
                                   "output.spectral.bins=1000"},
             3, &sc))
        return;
    setenv(UMB_MEMORY_ENV, "64G", 1);
    expect_refused(&sc, "image.width x image.height x output.spectral.bins", "16 TiB");
    unsetenv(UMB_MEMORY_ENV);
    umb_scene_free(&sc);
}

/* UMBRA_MEMORY_LIMIT=1K refuses even an 8 x 8 render; unset, the same render works. */
static void test_limit_env(void)
{
    umb_scene sc;
    if (load(NULL, 0, &sc))
        return;
    setenv(UMB_MEMORY_ENV, "1K", 1);
    expect_refused(&sc, "image.width x image.height = 8 x 8", "more than the 1.0 KiB");
    unsetenv(UMB_MEMORY_ENV);
    umb_image img;
    char err[1024] = "";
    CHECK(umb_render(&sc, 1, &img, NULL, NULL, err, sizeof err) == 0);
    if (!err[0]) {
        CHECK(img.rgba[0] != NULL && img.rays == 64);
        CHECK(img.error.pixels == 64 && img.error.incomplete == 0);
        umb_image_free(&img);
    }
    umb_scene_free(&sc);
}

/* A reference ray may take at most 16 x integrator.max_steps steps: with max_steps 10 the
 * Kerr reference (dopri5 at 1e-13, ~300 steps a ray) runs out of it, and the estimate says
 * it is incomplete instead of comparing against an unfinished ray. */
static void test_incomplete_estimate(void)
{
    umb_scene sc;
    if (load((const char *const[]){"spacetime.spin=0.5", "integrator.max_steps=10"}, 2, &sc))
        return;
    umb_image img;
    char err[1024] = "";
    CHECK(umb_render(&sc, 2, &img, NULL, NULL, err, sizeof err) == 0);
    if (!err[0]) {
        CHECK(img.error.pixels == 64);
        CHECK(img.error.incomplete > 0);
        CHECK(img.error.incomplete + img.error.class_mismatch <= 64);
        printf("max_steps 10: %lld of %d reference rays over their budget\n",
               img.error.incomplete, img.error.pixels);
        umb_image_free(&img);
    }
    umb_scene_free(&sc);

    if (load((const char *const[]){"spacetime.spin=0.5"}, 1, &sc))
        return;
    CHECK(umb_render(&sc, 2, &img, NULL, NULL, err, sizeof err) == 0);
    if (!err[0]) {
        CHECK(img.error.pixels == 64 && img.error.incomplete == 0);
        umb_image_free(&img);
    }
    umb_scene_free(&sc);
}

int main(void)
{
    test_estimate();
    test_huge_image_refused();
    test_limit_env();
    test_incomplete_estimate();
    CHECK_DONE();
}
