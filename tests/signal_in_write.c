/*
 * signal_in_write.c - an LD_PRELOAD library for the signal tests: the first write() or pwrite()
 * to an output's hidden temporary (a file named ".NAME.tmp.*", or "NAME.tmp.*" as older
 * writers named it) raises the signal UMBRA_TEST_SIGNAL in the writing process. So the signal
 * arrives exactly while a temporary exists, with no race against the clock. If the signal is
 * ignored, the write goes on as usual.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

static volatile sig_atomic_t raised;

static void maybe_raise(int fd)
{
    if (raised)
        return;
    const char *s = getenv("UMBRA_TEST_SIGNAL");
    if (!s || !*s)
        return;
    char link[64], target[4096];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    const ssize_t n = readlink(link, target, sizeof target - 1);
    if (n <= 0)
        return;
    target[n] = '\0';
    const char *base = strrchr(target, '/');
    base = base ? base + 1 : target;
    if (!strstr(base, ".tmp."))
        return;
    raised = 1;
    raise(atoi(s));
}

ssize_t write(int fd, const void *buf, size_t n)
{
    static ssize_t (*real)(int, const void *, size_t);
    if (!real)
        real = (ssize_t(*)(int, const void *, size_t))dlsym(RTLD_NEXT, "write");
    maybe_raise(fd);
    return real(fd, buf, n);
}

ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    static ssize_t (*real)(int, const void *, size_t, off_t);
    if (!real)
        real = (ssize_t(*)(int, const void *, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
    maybe_raise(fd);
    return real(fd, buf, n, off);
}

ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    static ssize_t (*real)(int, const void *, size_t, off_t);
    if (!real)
        real = (ssize_t(*)(int, const void *, size_t, off_t))dlsym(RTLD_NEXT, "pwrite64");
    maybe_raise(fd);
    return real(fd, buf, n, off);
}
