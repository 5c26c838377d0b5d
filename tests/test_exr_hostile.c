/*
 * test_exr_hostile.c - the reader's refusals of crafted EXR headers (tests/hostile_exr.h): a
 * data window whose chunks overflow the decoder's int32 strides is refused by size, before any
 * allocation; one that does not fit the memory limit is refused by the memory it needs; names
 * from the file reach the message escaped. Every refusal is one line.
 */
#include "io/exr.h"
#include "hostile_exr.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"

#ifndef UMBRA_BINARY_DIR
#define UMBRA_BINARY_DIR "/tmp"
#endif


#define CHECK_HAS(err, text)                                                                 \
    do {                                                                                     \
        if (!strstr((err), (text))) {                                                        \
            fprintf(stderr, "%s:%d: message lacks \"%s\": %s\n", __FILE__, __LINE__, (text), \
                    (err));                                                                  \
            check_failures++;                                                                \
        }                                                                                    \
    } while (0)

static char dir[1024];

static const char *file(const char *name)
{
    static char p[4][1200];
    static int k;
    k = (k + 1) % 4;
    snprintf(p[k], sizeof p[k], "%s/%s", dir, name);
    return p[k];
}

/* Reads path expecting a refusal; returns the message (static), checked to be one line. */
static const char *refusal(const char *path)
{
    static char err[2048];
    umb_exr_image img;
    err[0] = '\0';
    const int rc = umb_exr_read(path, 0, &img, err, sizeof err);
    CHECK(rc != 0);
    if (rc == 0)
        umb_exr_image_free(&img);
    CHECK(err[0] != '\0');
    CHECK(strchr(err, '\n') == NULL);
    CHECK(strncmp(err, path, strlen(path)) == 0);
    return err;
}

static void write_spec_at(const char *path, int x_min, long long w, long long h,
                          int compression, int nch, int type)
{
    static const char *const names[] = {"A", "B", "C", "D", "E", "F", "G", "H"};
    hostile_channel ch[64];
    char namebuf[64][8];
    for (int c = 0; c < nch; c++) {
        if (c < 8) {
            ch[c].name = names[c];
        } else {
            snprintf(namebuf[c], sizeof namebuf[c], "Z%02d", c);
            ch[c].name = namebuf[c];
        }
        ch[c].type = type, ch[c].x_sampling = 1, ch[c].y_sampling = 1;
    }
    hostile_spec s = {0};
    s.x_min = x_min, s.width = w, s.height = h;
    s.compression = compression, s.channels = ch, s.nchannels = nch;
    s.chunks_written = 4;   /* the reader must refuse from the header alone */
    CHECK(hostile_exr_write(path, &s) == 0);
}

static void write_spec(const char *path, long long w, long long h, int compression, int nch,
                       int type)
{
    write_spec_at(path, 0, w, h, compression, nch, type);
}

/* The audit's file: 536870913 x 2, ZIP, three half channels. 4 x width wraps int32 and a
 * chunk holds two lines: the decoder wrote about 2 GiB before the arrays (free(): invalid
 * pointer). Refused by its size before anything is allocated: the read also fails so (and not
 * for lack of memory) with 256 MiB of address space. */
static void wide_zip_refused_before_allocating(void)
{
    const char *path = file("wide.exr");
    CHECK(hostile_exr_preset("wide", path) == 0);
    const char *err = refusal(path);
    CHECK_HAS(err, "536870913 x 2 pixels");
    CHECK_HAS(err, "at most 178956970 pixels wide");
    if (UNDER_SANITIZER)
        return;
    int fd[2];
    CHECK(pipe(fd) == 0);
    const pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        const struct rlimit rl = {256u << 20, 256u << 20};
        setrlimit(RLIMIT_AS, &rl);
        umb_exr_image img;
        char e[1024] = "";
        const int rc = umb_exr_read(path, 0, &img, e, sizeof e);
        (void)!write(fd[1], e, strlen(e));
        _exit(rc != 0 ? 0 : 1);
    }
    close(fd[1]);
    char got[1024] = "";
    size_t n = 0;
    ssize_t r;
    while (n + 1 < sizeof got && (r = read(fd[0], got + n, sizeof got - 1 - n)) > 0)
        n += (size_t)r;
    got[n] = '\0';
    close(fd[0]);
    int status = 0;
    CHECK(waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0);
    CHECK_HAS(got, "at most 178956970 pixels wide");
}

/* The width bound is exact: one pixel less passes the size check (and is then refused by the
 * memory it needs, here under a 1 MiB limit). */
static void wide_bound_is_exact(void)
{
    setenv("UMBRA_MEMORY_LIMIT", "1M", 1);
    const char *path = file("bound.exr");
    write_spec(path, 178956970, 2, HOSTILE_ZIP, 3, 1);
    CHECK_HAS(refusal(path), "needs 10 GiB of memory");
    write_spec(path, 178956971, 2, HOSTILE_ZIP, 3, 1);
    CHECK_HAS(refusal(path), "at most 178956970 pixels wide");
    /* full 16-line chunks: 4 x width x 16 must fit int32 for float arrays */
    write_spec(path, 33554432, 64, HOSTILE_ZIP, 1, 1);
    CHECK_HAS(refusal(path), "at most 33554431 pixels wide");
    /* one line per chunk: the stride 4 x width itself */
    write_spec(path, 536870912, 1, HOSTILE_NONE, 1, 1);
    CHECK_HAS(refusal(path), "at most 536870911 pixels wide");
    unsetenv("UMBRA_MEMORY_LIMIT");
}

/* A data window wider than int32 is refused (by the library, which keeps coordinates within
 * +-2^30, before the reader's own bound). The largest window it lets through, 536870911 x
 * 1073741823 of one half channel, is counted in 64 bits (2 EiB, no wrap to a small number) and
 * refused by its memory. */
static void window_and_product_overflow(void)
{
    const char *path = file("window.exr");
    write_spec_at(path, INT32_MIN, 4294967295LL, 1, HOSTILE_NONE, 1, 1);
    CHECK_HAS(refusal(path), "data window");
    write_spec(path, 536870911, 1073741823, HOSTILE_NONE, 1, 1);
    CHECK_HAS(refusal(path), "reading 1 channel of 536870911x1073741823 needs 2.0 EiB of memory");
}

/* 16384 x 8192 of three half channels is 1.5 GiB as floats (an 800 KB file in the audit cost
 * 9.6 GB in umbra-tonemap): under UMBRA_MEMORY_LIMIT=1G refused with the size. The limit is
 * what refuses: a small file is refused just below its need and read (to its garbage) above. */
static void memory_limit_refuses_with_the_size(void)
{
    const char *path = file("big.exr");
    CHECK(hostile_exr_preset("big", path) == 0);
    setenv("UMBRA_MEMORY_LIMIT", "1G", 1);
    const char *err = refusal(path);
    CHECK_HAS(err, ": reading 3 channels of 16384x8192 needs 1.5 GiB of memory, more than the "
                   "1.0 GiB available (set UMBRA_MEMORY_LIMIT");

    const char *small = file("small.exr");
    write_spec(small, 1024, 512, HOSTILE_ZIP, 3, 1);   /* 6 MiB + 288 KiB of chunk buffers */
    setenv("UMBRA_MEMORY_LIMIT", "6M", 1);
    CHECK_HAS(refusal(small), "needs 6.3 MiB of memory, more than the 6.0 MiB available");
    setenv("UMBRA_MEMORY_LIMIT", "7M", 1);
    err = refusal(small);
    CHECK(strstr(err, "memory") == NULL);
    CHECK_HAS(err, "cannot read scanlines at y=0");
    unsetenv("UMBRA_MEMORY_LIMIT");
}

static int has_control(const char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 || *s == 0x7f)
            return 1;
    return 0;
}

/* A channel named "\x1b]0;PWNED\x07" sets the terminal's title when printed raw: quoted
 * escaped, by the reader (subsampled channel) and in the library's own message (a channel
 * list cut short in that channel). */
static void file_names_escaped_in_messages(void)
{
    const char *path = file("escape.exr");
    CHECK(hostile_exr_preset("escape", path) == 0);
    const char *err = refusal(path);
    CHECK(!has_control(err));
    CHECK_HAS(err, "channel \"\\x1b]0;PWNED\\x07\" is subsampled");

    path = file("escape-lib.exr");
    CHECK(hostile_exr_preset("escape-lib", path) == 0);
    err = refusal(path);
    CHECK(!has_control(err));
    CHECK_HAS(err, "\\x1b]0;PWNED\\x07");
}

int main(void)
{
    snprintf(dir, sizeof dir, "%s/test_exr_hostile.XXXXXX", UMBRA_BINARY_DIR);
    if (!mkdtemp(dir)) {
        perror(dir);
        return 1;
    }
    unsetenv("UMBRA_MEMORY_LIMIT");
    wide_zip_refused_before_allocating();
    wide_bound_is_exact();
    window_and_product_overflow();
    memory_limit_refuses_with_the_size();
    file_names_escaped_in_messages();
    const char *names[] = {"wide.exr", "bound.exr", "window.exr", "big.exr", "small.exr",
                           "escape.exr", "escape-lib.exr"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++)
        remove(file(names[i]));
    rmdir(dir);
    CHECK_DONE();
}
