/*
 * memory.h - how much a run may allocate, checked before the allocation, and size arithmetic
 * that cannot wrap.
 *
 * A scene's image size or a file's data window says how much memory the work will take long
 * before it is taken; refusing then, with the size in the message, beats the kernel's OOM
 * killer or a bare allocation failure half-way through.
 */
#ifndef UMBRA_MEMORY_H
#define UMBRA_MEMORY_H

#include <stddef.h>
#include <stdint.h>

/* The environment variable that sets the limit explicitly, in bytes with an optional binary
 * suffix K, M, G or T ("48G"); it may lower or raise the default. */
#define UMB_MEMORY_ENV "UMBRA_MEMORY_LIMIT"

/* Bytes this process may still allocate: UMBRA_MEMORY_LIMIT when set and valid, otherwise the
 * smaller of what the machine has free (MemAvailable + SwapFree of /proc/meminfo) and what the
 * address-space and data rlimits leave (an invalid UMBRA_MEMORY_LIMIT counts as unset here;
 * umb_memory_check refuses it). UINT64_MAX when nothing is known. */
uint64_t umb_memory_limit(void);

/* 0 when need bytes fit under umb_memory_limit(); otherwise -1 with one line in err:
 * "<subject>: <what> needs 9.6 GiB of memory, more than the 3.1 GiB available (set
 * UMBRA_MEMORY_LIMIT to change the limit)". subject is a file name or a scene key. A set but
 * invalid UMBRA_MEMORY_LIMIT is refused too (-1, a line saying what is allowed). */
int umb_memory_check(uint64_t need, const char *subject, const char *what, char *err,
                     size_t errlen);

/* Formats bytes as "9.6 GiB" / "512 KiB" / "17 bytes" into buf; returns buf. */
char *umb_memory_format(uint64_t bytes, char *buf, size_t n);

/* *out = a * b (and + c for umb_size_muladd); returns 0, or -1 (and *out = SIZE_MAX) when the
 * result does not fit in size_t. */
static inline int umb_size_mul(size_t a, size_t b, size_t *out)
{
    if (__builtin_mul_overflow(a, b, out)) {
        *out = SIZE_MAX;
        return -1;
    }
    return 0;
}

static inline int umb_size_muladd(size_t a, size_t b, size_t c, size_t *out)
{
    if (__builtin_mul_overflow(a, b, out) || __builtin_add_overflow(*out, c, out)) {
        *out = SIZE_MAX;
        return -1;
    }
    return 0;
}

#endif
