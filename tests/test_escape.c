/*
 * test_escape.c - umb_escape (src/io/escape.h): printable ASCII and well-formed UTF-8 are kept,
 * everything a terminal could act on or that is not UTF-8 becomes \xNN, a backslash is doubled
 * (so an escape in the output always means an escaped byte), and a short buffer cuts the text
 * between characters or escapes, never inside one.
 */
#include "io/escape.h"

#include <stdio.h>
#include <string.h>

#include "check.h"

/* Escapes in[0..len) into a large buffer and compares with want. */
static void expect(const char *in, size_t len, const char *want, int line)
{
    char out[512];
    umb_escape(out, sizeof out, in, len);
    if (strcmp(out, want) != 0) {
        fprintf(stderr, "%s:%d: escaped to \"%s\", want \"%s\"\n", __FILE__, line, out, want);
        check_failures++;
    }
}
#define EXPECT(lit, want) expect(lit, sizeof lit - 1, want, __LINE__)

static void kept(void)
{
    EXPECT("Hello, world ~ {}[]|'\"`", "Hello, world ~ {}[]|'\"`");
    EXPECT("", "");
    EXPECT("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80", "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80");
    EXPECT("\xc2\xa0nbsp", "\xc2\xa0nbsp");                       /* U+00A0: first after C1 */
    EXPECT("\xef\xbf\xbd \xf4\x8f\xbf\xbf", "\xef\xbf\xbd \xf4\x8f\xbf\xbf"); /* U+FFFD, U+10FFFF */
    char out[64];
    CHECK(strcmp(umb_escape(out, sizeof out, "plain", (size_t)-1), "plain") == 0);
    CHECK(strcmp(umb_escape(out, sizeof out, NULL, 3), "") == 0);
}

static void escaped(void)
{
    /* C0 controls, DEL, NUL inside the given length */
    EXPECT("\x1b]0;PWNED\x07", "\\x1b]0;PWNED\\x07");
    EXPECT("a\nb\rc\td", "a\\x0ab\\x0dc\\x09d");
    EXPECT("\x7f", "\\x7f");
    EXPECT("a\0b", "a\\x00b");
    /* C1 controls (U+0080..U+009F, CSI as U+009B), each byte escaped */
    EXPECT("\xc2\x9b" "31m", "\\xc2\\x9b31m");
    EXPECT("\xc2\x80\xc2\x9f", "\\xc2\\x80\\xc2\\x9f");
    /* bytes that are not UTF-8: a lone 8-bit CSI, continuation bytes, FE/FF, F5+ leads */
    EXPECT("\x9b" "2J", "\\x9b2J");
    EXPECT("\x80\xbf\xfe\xff\xf5\x80\x80\x80", "\\x80\\xbf\\xfe\\xff\\xf5\\x80\\x80\\x80");
    /* overlong forms (of '/' and NUL), surrogates, above U+10FFFF */
    EXPECT("\xc0\xaf", "\\xc0\\xaf");
    EXPECT("\xc1\xbf", "\\xc1\\xbf");
    EXPECT("\xe0\x80\xaf", "\\xe0\\x80\\xaf");
    EXPECT("\xf0\x80\x80\xaf", "\\xf0\\x80\\x80\\xaf");
    EXPECT("\xc0\x80", "\\xc0\\x80");
    EXPECT("\xed\xa0\x80", "\\xed\\xa0\\x80");
    EXPECT("\xed\xbf\xbf", "\\xed\\xbf\\xbf");
    EXPECT("\xf4\x90\x80\x80", "\\xf4\\x90\\x80\\x80");
    /* a sequence cut short: by the end, or by a byte that does not continue it */
    EXPECT("a\xe2\x82", "a\\xe2\\x82");
    EXPECT("\xe2" "A\xe2\x82" "B", "\\xe2A\\xe2\\x82B");
    /* the backslash itself, so that "\x1b" in the output always was one byte */
    EXPECT("a\\b", "a\\\\b");
    EXPECT("\\x1b", "\\\\x1b");
}

/* Length of the token (one escape or one kept character) at s of an escaped string. */
static size_t token(const char *s)
{
    if (s[0] == '\\')
        return s[1] == '\\' ? 2 : 4;
    const unsigned char c = (unsigned char)s[0];
    return c < 0x80 ? 1 : c < 0xe0 ? 2 : c < 0xf0 ? 3 : 4;
}

/* For every buffer size: the output is the full output cut after a whole token, the longest
 * such cut that fits with its NUL. */
static void truncation(void)
{
    static const char in[] = "a\x1b\xc3\xa9\\b\xf0\x9f\x98\x80\x07z\xff\xe2\x82\xac";
    char full[256], out[256];
    umb_escape(full, sizeof full, in, sizeof in - 1);
    const size_t flen = strlen(full);
    for (size_t n = 1; n <= flen + 1; n++) {
        memset(out, 'X', sizeof out);
        umb_escape(out, n, in, sizeof in - 1);
        const size_t len = strnlen(out, n);
        CHECK(len < n);                          /* NUL-terminated within n */
        CHECK(strncmp(out, full, len) == 0);     /* a prefix of the whole */
        CHECK(out[n] == 'X' || n == sizeof out); /* nothing written past n */
        size_t cut = 0;
        while (cut < len)
            cut += token(full + cut);
        if (cut != len) {
            fprintf(stderr, "%s:%d: n=%zu: cut inside a token: \"%s\"\n", __FILE__, __LINE__, n,
                    out);
            check_failures++;
        }
        if (len < flen && len + token(full + len) < n) {
            fprintf(stderr, "%s:%d: n=%zu: stopped early: \"%s\"\n", __FILE__, __LINE__, n, out);
            check_failures++;
        }
    }
    out[0] = 'X';
    umb_escape(out, 0, in, sizeof in - 1);       /* n = 0: nothing written at all */
    CHECK(out[0] == 'X');
}

static void inplace(void)
{
    char buf[32] = "t\x1b[2J\xc3\xa9\\";
    CHECK(strcmp(umb_escape_inplace(buf, sizeof buf), "t\\x1b[2J\xc3\xa9\\\\") == 0);
    char small[8] = "ab\x07" "cdef";   /* "ab\x07c" and its NUL fill the 8 bytes */
    umb_escape_inplace(small, sizeof small);
    CHECK(strcmp(small, "ab\\x07c") == 0);
}

int main(void)
{
    kept();
    escaped();
    truncation();
    inplace();
    CHECK_DONE();
}
