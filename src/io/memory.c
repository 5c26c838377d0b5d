/* memory.c - see memory.h. */
#include "io/memory.h"

#include "io/escape.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

/* Parses "123", "48G", "1.5T" (binary suffixes, case-insensitive, optional trailing "B"/"iB").
 * Returns 0 and *out, or -1. */
static int parse_bytes(const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    const double v = strtod(s, &end);
    if (end == s || errno || !(v >= 0.0))
        return -1;
    double mul = 1.0;
    switch (*end) {
    case 'k': case 'K': mul = 1024.0; end++; break;
    case 'm': case 'M': mul = 1024.0 * 1024.0; end++; break;
    case 'g': case 'G': mul = 1024.0 * 1024.0 * 1024.0; end++; break;
    case 't': case 'T': mul = 1024.0 * 1024.0 * 1024.0 * 1024.0; end++; break;
    default: break;
    }
    if (mul > 1.0 && (*end == 'i' || *end == 'I'))
        end++;
    if (*end == 'b' || *end == 'B')
        end++;
    if (*end)
        return -1;
    const double b = v * mul;
    *out = b >= 1.8e19 ? UINT64_MAX : (uint64_t)b;
    return 0;
}

/* MemAvailable + SwapFree in bytes, or UINT64_MAX if /proc/meminfo cannot be read. */
static uint64_t machine_free(void)
{
    FILE *f = fopen("/proc/meminfo", "re");
    if (!f)
        return UINT64_MAX;
    char line[256];
    unsigned long long avail = 0, swap = 0;
    int have = 0;
    while (fgets(line, sizeof line, f)) {
        unsigned long long kb;
        if (sscanf(line, "MemAvailable: %llu kB", &kb) == 1)
            avail = kb, have = 1;
        else if (sscanf(line, "SwapFree: %llu kB", &kb) == 1)
            swap = kb;
    }
    fclose(f);
    return have ? (uint64_t)(avail + swap) * 1024u : UINT64_MAX;
}

/* Bytes of address space in use now (VmSize), for the room an RLIMIT_AS leaves. */
static uint64_t address_space_used(void)
{
    FILE *f = fopen("/proc/self/status", "re");
    if (!f)
        return 0;
    char line[256];
    unsigned long long kb = 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "VmSize: %llu kB", &kb) == 1)
            break;
    fclose(f);
    return (uint64_t)kb * 1024u;
}

uint64_t umb_memory_limit(void)
{
    const char *env = getenv(UMB_MEMORY_ENV);
    uint64_t v;
    if (env && *env && parse_bytes(env, &v) == 0)
        return v;
    uint64_t lim = machine_free();
    struct rlimit rl;
    const uint64_t used = address_space_used();
    if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
        const uint64_t room = (uint64_t)rl.rlim_cur > used ? (uint64_t)rl.rlim_cur - used : 0;
        if (room < lim)
            lim = room;
    }
    if (getrlimit(RLIMIT_DATA, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY &&
        (uint64_t)rl.rlim_cur < lim)
        lim = (uint64_t)rl.rlim_cur;
    return lim;
}

char *umb_memory_format(uint64_t bytes, char *buf, size_t n)
{
    static const char *const unit[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    if (bytes < 1024) {
        snprintf(buf, n, "%llu bytes", (unsigned long long)bytes);
        return buf;
    }
    double v = (double)bytes / 1024.0;
    int u = 0;
    /* thresholds where the printed figure rounds up: 1023.7 KiB is "1.0 MiB", not "1024 KiB" */
    while (v >= 1023.5 && u < 5)
        v /= 1024.0, u++;
    snprintf(buf, n, v < 9.95 ? "%.1f %s" : "%.0f %s", v, unit[u]);
    return buf;
}

int umb_memory_check(uint64_t need, const char *subject, const char *what, char *err,
                     size_t errlen)
{
    /* A limit the user set but mistyped is refused, not silently replaced by the default. */
    const char *env = getenv(UMB_MEMORY_ENV);
    uint64_t v;
    if (env && *env && parse_bytes(env, &v) != 0) {
        if (err && errlen) {
            char shown[64];
            umb_escape(shown, sizeof shown, env, (size_t)-1);
            snprintf(err, errlen,
                     UMB_MEMORY_ENV "='%s' is not allowed (bytes with an optional binary suffix "
                     "K, M, G or T, e.g. 48G)", shown);
        }
        return -1;
    }
    const uint64_t lim = umb_memory_limit();
    if (need <= lim)
        return 0;
    if (err && errlen) {
        char a[32], b[32];
        snprintf(err, errlen,
                 "%s: %s needs %s of memory, more than the %s available (set " UMB_MEMORY_ENV
                 " to change the limit)",
                 subject ? subject : "(input)", what ? what : "this work",
                 umb_memory_format(need, a, sizeof a), umb_memory_format(lim, b, sizeof b));
    }
    return -1;
}
