/*
 * fuzz_common.h - what the libFuzzer harnesses share: the input as a file (the loaders under
 * test take paths) and the checks every refusal message must pass.
 *
 * Header-only so that each harness is one translation unit plus the project's libraries.
 */
#ifndef UMBRA_FUZZ_COMMON_H
#define UMBRA_FUZZ_COMMON_H

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/memory.h"

/* The allocation limit the harnesses run under: well below libFuzzer's -rss_limit_mb, so that a
 * loader that estimates its memory refuses before allocating instead of tripping the limit. */
#define FUZZ_MEMORY_LIMIT "256M"

static char fuzz_path[4096];
static int fuzz_fd = -1;

static inline void fuzz_remove_file(void)
{
    if (fuzz_path[0])
        unlink(fuzz_path);
}

/* One scratch file per process, in $TMPDIR (the CTest runner points it into the build tree),
 * rewritten for each input. kind names it ("scene", "exr"); the loaders ignore the name. */
static inline void fuzz_setup(const char *kind)
{
    setenv(UMB_MEMORY_ENV, FUZZ_MEMORY_LIMIT, 0);
    const char *dir = getenv("TMPDIR");
    if (!dir || !dir[0])
        dir = "/tmp";
    snprintf(fuzz_path, sizeof fuzz_path, "%s/umbra-fuzz-%s-XXXXXX", dir, kind);
    fuzz_fd = mkstemp(fuzz_path);
    if (fuzz_fd < 0) {
        fprintf(stderr, "fuzz: cannot create a scratch file in %s: %s\n", dir, strerror(errno));
        exit(2);
    }
    atexit(fuzz_remove_file);
}

/* Replaces the scratch file's content with data[0..size). Returns its path. The file is
 * overwritten and then cut to size: truncating it to 0 first would free and refault its page
 * cache on every input (a third of the run time). */
static inline const char *fuzz_write(const uint8_t *data, size_t size)
{
    size_t done = 0;
    while (done < size) {
        ssize_t n = pwrite(fuzz_fd, data + done, size - done, (off_t)done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            perror("fuzz: pwrite");
            abort();
        }
        done += (size_t)n;
    }
    if (ftruncate(fuzz_fd, (off_t)size) != 0) {
        perror("fuzz: ftruncate");
        abort();
    }
    return fuzz_path;
}

/* A refusal must be one non-empty line of printable text: file content quoted in it is escaped
 * (no terminal control sequences, no newlines). UMBRA_FUZZ_MESSAGES=0 turns the check off,
 * to look for crashes alone. Aborts (a libFuzzer finding) with the message shown escaped. */
static inline void fuzz_check_message(const char *what, const char *err)
{
    static int enabled = -1;
    if (enabled < 0) {
        const char *e = getenv("UMBRA_FUZZ_MESSAGES");
        enabled = !(e && strcmp(e, "0") == 0);
    }
    if (!enabled)
        return;
    const char *bad = NULL;
    if (!err[0])
        bad = "is empty";
    for (const unsigned char *p = (const unsigned char *)err; !bad && *p; p++)
        if (*p < 0x20 || *p == 0x7f)
            bad = "holds a control byte";
    if (!bad)
        return;
    fprintf(stderr, "fuzz: the message of %s %s: \"", what, bad);
    for (const unsigned char *p = (const unsigned char *)err; *p; p++)
        fprintf(stderr, *p < 0x20 || *p >= 0x7f || *p == '"' || *p == '\\' ? "\\x%02x" : "%c",
                *p);
    fprintf(stderr, "\"\n");
    abort();
}

#endif
