/* test_scene_hostile.c - scene text written to hurt: hundreds of thousands of keys, far-apart
 * duplicates, huge lists, terminal escape sequences in keys, values, --set text and file names.
 * Each must be refused with one line, in well under the CTest TIMEOUT (20 s; a quadratic key
 * check took minutes on the first case). */
#include "scene/scene.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"


/* A growing text buffer. */
typedef struct {
    char *p;
    size_t n, cap;
} text;

static void add(text *t, const char *fmt, ...)
{
    char line[256];
    va_list ap;
    va_start(ap, fmt);
    const int k = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (t->n + (size_t)k + 1 > t->cap) {
        t->cap = t->cap ? 2 * t->cap : 1 << 16;
        while (t->n + (size_t)k + 1 > t->cap)
            t->cap *= 2;
        t->p = realloc(t->p, t->cap);
        if (!t->p) {
            fprintf(stderr, "out of memory\n");
            exit(2);
        }
    }
    memcpy(t->p + t->n, line, (size_t)k + 1);
    t->n += (size_t)k;
}

/* No control byte (C0, DEL) anywhere in the message: it is safe to print on a terminal. */
static int printable(const char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 || *s == 0x7f)
            return 0;
    return 1;
}

/* The load must fail within max_s seconds with one printable line holding every needle. */
static void expect_refused_at(int line, const char *scene, const char *name,
                              const char *const *sets, int nsets, double max_s, ...)
{
    umb_scene s;
    char err[1024] = "";
    const clock_t t0 = clock();
    const int rc = umb_scene_load_string(scene, name, sets, nsets, &s, err, sizeof err);
    const double dt = (double)(clock() - t0) / CLOCKS_PER_SEC;
    if (!rc) {
        fprintf(stderr, "%s:%d: load succeeded, expected a refusal\n", __FILE__, line);
        check_failures++;
        umb_scene_free(&s);
        return;
    }
    if (dt > max_s) {
        fprintf(stderr, "%s:%d: refusal took %.2f s (at most %.2f): %s\n", __FILE__, line, dt,
                max_s, err);
        check_failures++;
    }
    if (!printable(err)) {
        fprintf(stderr, "%s:%d: message holds a control byte\n", __FILE__, line);
        check_failures++;
    }
    va_list ap;
    va_start(ap, max_s);
    for (const char *needle; (needle = va_arg(ap, const char *));)
        if (!strstr(err, needle)) {
            fprintf(stderr, "%s:%d: message lacks \"%s\": %s\n", __FILE__, line, needle, err);
            check_failures++;
        }
    va_end(ap);
    printf("refused in %.3f s: %s\n", dt, err);
}
#define EXPECT_REFUSED(scene, sets, nsets, max_s, ...)                                         \
    expect_refused_at(__LINE__, scene, "x.yaml", sets, nsets, max_s, __VA_ARGS__,             \
                      (const char *)NULL)

/* 300,000 unknown keys in one section: refused at the first, not after building them all. */
static void test_many_unknown_keys(void)
{
    text t = {0};
    add(&t, "camera:\n");
    for (int i = 0; i < 300000; i++)
        add(&t, "  k%d: 1\n", i);
    EXPECT_REFUSED(t.p, NULL, 0, 2.0, "x.yaml:2:", "unknown key 'camera.k0'",
                   "known keys in camera: model");
    free(t.p);
}

/* 99,000 keys under a leaf key (no schema check there): the mapping is built with its
 * duplicate check in constant time per key, then refused by the key's converter. */
static void test_big_mapping_under_a_leaf(void)
{
    text t = {0};
    add(&t, "camera:\n  fov:\n");
    for (int i = 0; i < 99000; i++)
        add(&t, "    k%d: 1\n", i);
    EXPECT_REFUSED(t.p, NULL, 0, 5.0, "x.yaml:3:", "camera.fov: a mapping is not a number");
    free(t.p);
}

/* Duplicates far apart are still found, with both lines named. */
static void test_far_duplicates(void)
{
    text t = {0};
    add(&t, "camera:\n  fov: 40\n");
    for (int i = 0; i < 2000; i++)
        add(&t, "  # filler %d\n", i);
    add(&t, "  distance: 30\n  fov: 41\n");
    EXPECT_REFUSED(t.p, NULL, 0, 1.0, "x.yaml:2004:", "duplicate key 'camera.fov'",
                   "first given at line 2)");
    free(t.p);

    text u = {0};
    add(&u, "camera:\n  fov:\n");
    for (int i = 0; i < 90000; i++)
        add(&u, "    k%d: 1\n", i);
    add(&u, "    k7: 2\n");
    EXPECT_REFUSED(u.p, NULL, 0, 5.0, "x.yaml:90003:", "duplicate key 'camera.fov.k7'",
                   "first given at line 10)");
    free(u.p);
}

/* A 16 MiB scene could hold 8 million list items; the tree stops at UMB_YTREE_MAX_NODES. */
static void test_value_cap(void)
{
    text t = {0};
    add(&t, "output:\n  aovs: [");
    for (int i = 0; i < 150000; i++)
        add(&t, "%sa", i ? "," : "");
    add(&t, "]\n");
    EXPECT_REFUSED(t.p, NULL, 0, 5.0, "x.yaml:2:", "more than 100000 YAML values");
    free(t.p);
}

/* ESC ... BEL (an xterm title sequence) in a value, a key, --set text, a file name and invalid
 * UTF-8: each shown as \xNN, never as the raw byte. */
static void test_escapes(void)
{
    EXPECT_REFUSED("camera:\n  model: \"\\e]0;PWNED\\a\"\n", NULL, 0, 1.0, "x.yaml:2:",
                   "camera.model: '\\x1b]0;PWNED\\x07' is not one of the allowed values");
    EXPECT_REFUSED("camera:\n  \"\\e[31mzoom\": 1\n", NULL, 0, 1.0, "x.yaml:2:",
                   "unknown key 'camera.\\x1b[31mzoom'");
    EXPECT_REFUSED("\"\\e]0;x\\a\": 1\n", NULL, 0, 1.0, "unknown key '\\x1b]0;x\\x07'");
    EXPECT_REFUSED("camera:\n  fov: 1\n  \"fov\": 2\n  \"\\e\": 1\n", NULL, 0, 1.0,
                   "duplicate key 'camera.fov'");
    EXPECT_REFUSED("camera:\n  model: \"\\e[2J\"\n  \"\\e[2J\": 1\n", NULL, 0, 1.0,
                   "unknown key 'camera.\\x1b[2J'");
    const char *const set_value[] = {"camera.model=\"\x1b]0;PWNED\x07\""};
    EXPECT_REFUSED(NULL, set_value, 1, 1.0, "--set camera.model=\"\\x1b]0;PWNED\\x07\"",
                   "camera.model");
    const char *const set_plain[] = {"camera.fov=\x1b[2J"};
    EXPECT_REFUSED(NULL, set_plain, 1, 1.0, "--set camera.fov=\\x1b[2J");
    const char *const set_key[] = {"camera.\x1b[31mfov=1"};
    EXPECT_REFUSED(NULL, set_key, 1, 1.0, "unknown key 'camera.\\x1b[31mfov'");
    /* libyaml's own problem text about the bytes, and a non-UTF-8 byte. */
    EXPECT_REFUSED("camera:\n  model: \xff\x1b\n", NULL, 0, 1.0, "x.yaml:", "UTF-8");
    expect_refused_at(__LINE__, "camera: {fov: 0}\n", "sc\x1b]0;x\x07.yaml", NULL, 0, 1.0,
                      "sc\\x1b]0;x\\x07.yaml:1:", (const char *)NULL);
}

int main(void)
{
    test_many_unknown_keys();
    test_big_mapping_under_a_leaf();
    test_far_duplicates();
    test_value_cap();
    test_escapes();
    CHECK_DONE();
}
