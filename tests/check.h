/* check.h - the few assertion macros the unit tests share. */
#ifndef UMBRA_TEST_CHECK_H
#define UMBRA_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures = 0;

/* Sanitizer runtimes reserve terabytes of address space and abort rather than fail an
 * allocation: tests that set RLIMIT_AS or provoke allocation failures skip under them. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || \
    __has_feature(thread_sanitizer)
#define UNDER_SANITIZER 1
#endif
#endif
#ifndef UNDER_SANITIZER
#define UNDER_SANITIZER 0
#endif

#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (!(cond)) {                                                                \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            check_failures++;                                                         \
        }                                                                             \
    } while (0)

/* |got - want| <= tol, reporting both values. */
#define CHECK_NEAR(got, want, tol)                                                          \
    do {                                                                                    \
        const double g_ = (got), w_ = (want), t_ = (tol);                                   \
        if (!(fabs(g_ - w_) <= t_)) {                                                       \
            fprintf(stderr, "%s:%d: %s = %.12g, want %.12g +- %.3g (off by %.3g)\n",        \
                    __FILE__, __LINE__, #got, g_, w_, t_, g_ - w_);                         \
            check_failures++;                                                               \
        }                                                                                   \
    } while (0)

/* Like CHECK, plus a printf-style account of what was found instead. */
#define CHECK_MSG(cond, ...)                                                         \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                            \
            fputc('\n', stderr);                                                     \
            check_failures++;                                                        \
        }                                                                            \
    } while (0)

#define CHECK_DONE()                                                           \
    do {                                                                       \
        if (check_failures)                                                    \
            fprintf(stderr, "%d check(s) failed\n", check_failures);          \
        else                                                                   \
            printf("all checks passed\n");                                     \
        return check_failures ? 1 : 0;                                         \
    } while (0)

#endif
