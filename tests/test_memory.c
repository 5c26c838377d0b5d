/*
 * test_memory.c - umb_memory (src/io/memory.h): UMBRA_MEMORY_LIMIT's syntax, the check's
 * pass/refuse boundary and message, the size formatting it uses, and the overflow-checked
 * size products.
 */
#include "io/memory.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static uint64_t limit_with(const char *value)
{
    setenv(UMB_MEMORY_ENV, value, 1);
    const uint64_t v = umb_memory_limit();
    unsetenv(UMB_MEMORY_ENV);
    return v;
}

static void limit_syntax(void)
{
    CHECK(limit_with("1G") == 1073741824u);
    CHECK(limit_with("512M") == 536870912u);
    CHECK(limit_with("512m") == 536870912u);
    CHECK(limit_with("64K") == 65536u);
    CHECK(limit_with("2T") == 2199023255552u);
    CHECK(limit_with("1.5G") == 1610612736u);
    CHECK(limit_with("2GiB") == 2147483648u);
    CHECK(limit_with("2GB") == 2147483648u);
    CHECK(limit_with("123456") == 123456u);
    CHECK(limit_with("0") == 0u);
    CHECK(limit_with("1e30") == UINT64_MAX);   /* saturates, does not wrap */

    /* Garbage is not a limit (umb_memory_check refuses it): the default applies here. Free
     * memory moves between two calls, hence the tolerance. */
    unsetenv(UMB_MEMORY_ENV);
    const uint64_t def = umb_memory_limit();
    static const char *const garbage[] = {"lots", "12Q", "-1G", "nan", "1G2", "G", "1 G", "0x"};
    for (size_t i = 0; i < sizeof garbage / sizeof *garbage; i++) {
        const uint64_t v = limit_with(garbage[i]);
        const uint64_t d = v > def ? v - def : def - v;
        if (!(d <= def / 10 + (64u << 20))) {
            fprintf(stderr, "%s:%d: UMBRA_MEMORY_LIMIT=%s gives %llu, the default is %llu\n",
                    __FILE__, __LINE__, garbage[i], (unsigned long long)v,
                    (unsigned long long)def);
            check_failures++;
        }
    }
    CHECK(def > 0);
}

static void check_boundary_and_message(void)
{
    char err[512];
    setenv(UMB_MEMORY_ENV, "1G", 1);
    err[0] = '\0';
    CHECK(umb_memory_check(1073741824u, "f.exr", "reading", err, sizeof err) == 0);
    CHECK(err[0] == '\0');
    CHECK(umb_memory_check(0, "f.exr", "reading", err, sizeof err) == 0);
    CHECK(umb_memory_check(1073741825u, "f.exr", "reading", err, sizeof err) == -1);
    CHECK(umb_memory_check(1610612736u, "big.exr", "reading 3 channels of 16384x8192", err,
                           sizeof err) == -1);
    CHECK(strcmp(err, "big.exr: reading 3 channels of 16384x8192 needs 1.5 GiB of memory, more "
                      "than the 1.0 GiB available (set UMBRA_MEMORY_LIMIT to change the limit)") ==
          0);
    CHECK(strchr(err, '\n') == NULL);
    CHECK(umb_memory_check(UINT64_MAX, "x", NULL, NULL, 0) == -1);   /* no message wanted */
    char tiny[8];
    CHECK(umb_memory_check(UINT64_MAX, "x", "y", tiny, sizeof tiny) == -1);
    CHECK(strlen(tiny) == sizeof tiny - 1);
    setenv(UMB_MEMORY_ENV, "1e30", 1);
    CHECK(umb_memory_check(UINT64_MAX, "x", "y", err, sizeof err) == 0);
    /* a mistyped limit is refused, whatever the need, and its text is escaped */
    setenv(UMB_MEMORY_ENV, "lots\x1b", 1);
    CHECK(umb_memory_check(1, "x", "y", err, sizeof err) == -1);
    CHECK(strcmp(err, "UMBRA_MEMORY_LIMIT='lots\\x1b' is not allowed (bytes with an optional "
                      "binary suffix K, M, G or T, e.g. 48G)") == 0);
    unsetenv(UMB_MEMORY_ENV);
}

static void format(void)
{
    char b[32];
    CHECK(strcmp(umb_memory_format(0, b, sizeof b), "0 bytes") == 0);
    CHECK(strcmp(umb_memory_format(1023, b, sizeof b), "1023 bytes") == 0);
    CHECK(strcmp(umb_memory_format(1024, b, sizeof b), "1.0 KiB") == 0);
    CHECK(strcmp(umb_memory_format(1536, b, sizeof b), "1.5 KiB") == 0);
    CHECK(strcmp(umb_memory_format(10240, b, sizeof b), "10 KiB") == 0);
    CHECK(strcmp(umb_memory_format(1610612736u, b, sizeof b), "1.5 GiB") == 0);
    CHECK(strcmp(umb_memory_format(UINT64_MAX, b, sizeof b), "16 EiB") == 0);
    /* just under a unit: the next unit, not "1024 KiB" (nor "10.0 MiB" for 9.99 MiB) */
    CHECK(strcmp(umb_memory_format(1048575, b, sizeof b), "1.0 MiB") == 0);
    CHECK(strcmp(umb_memory_format(10480000, b, sizeof b), "10 MiB") == 0);
}

static void size_products(void)
{
    size_t out = 0;
    CHECK(umb_size_mul(SIZE_MAX / 2, 2, &out) == 0 && out == SIZE_MAX - 1);
    CHECK(umb_size_mul(SIZE_MAX / 2 + 1, 2, &out) == -1 && out == SIZE_MAX);
    CHECK(umb_size_mul(0, SIZE_MAX, &out) == 0 && out == 0);
    CHECK(umb_size_mul((size_t)1 << 32, (size_t)1 << 32, &out) == -1 && out == SIZE_MAX);
    CHECK(umb_size_mul(536870913u, 4, &out) == 0 && out == 2147483652u);
    CHECK(umb_size_muladd(3, 5, 7, &out) == 0 && out == 22);
    CHECK(umb_size_muladd(SIZE_MAX / 2, 2, 1, &out) == 0 && out == SIZE_MAX);
    CHECK(umb_size_muladd(SIZE_MAX / 2, 2, 2, &out) == -1 && out == SIZE_MAX);   /* the add */
    CHECK(umb_size_muladd(SIZE_MAX, 2, 0, &out) == -1 && out == SIZE_MAX);       /* the mul */
}

int main(void)
{
    limit_syntax();
    check_boundary_and_message();
    format();
    size_products();
    CHECK_DONE();
}
