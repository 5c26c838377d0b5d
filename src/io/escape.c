/* escape.c - see escape.h. */
#include "io/escape.h"

#include <stdlib.h>
#include <string.h>

/* Length of the well-formed UTF-8 sequence at s (RFC 3629: no overlongs, no surrogates, at
 * most U+10FFFF), or 0 if the bytes there are not one. */
static size_t utf8_len(const unsigned char *s, size_t avail, unsigned long *cp)
{
    const unsigned char c = s[0];
    size_t k;
    unsigned long v, min;
    if (c < 0x80) {
        *cp = c;
        return 1;
    } else if (c >= 0xc2 && c <= 0xdf) {
        k = 2, v = c & 0x1f, min = 0x80;
    } else if (c >= 0xe0 && c <= 0xef) {
        k = 3, v = c & 0x0f, min = 0x800;
    } else if (c >= 0xf0 && c <= 0xf4) {
        k = 4, v = c & 0x07, min = 0x10000;
    } else {
        return 0;
    }
    if (avail < k)
        return 0;
    for (size_t i = 1; i < k; i++) {
        if ((s[i] & 0xc0) != 0x80)
            return 0;
        v = (v << 6) | (s[i] & 0x3f);
    }
    if (v < min || v > 0x10ffff || (v >= 0xd800 && v <= 0xdfff))
        return 0;
    *cp = v;
    return k;
}

char *umb_escape(char *out, size_t n, const char *in, size_t len)
{
    static const char hex[] = "0123456789abcdef";
    if (!out || n == 0)
        return out;
    if (!in)
        in = "", len = 0;   /* no text: nothing to read, whatever len says */
    if (len == (size_t)-1)
        len = strlen(in);
    const unsigned char *s = (const unsigned char *)in;
    size_t o = 0, i = 0;
    while (i < len) {
        unsigned long cp = 0;
        size_t k = utf8_len(s + i, len - i, &cp);
        const int control = k == 0 || cp < 0x20 || cp == 0x7f || (cp >= 0x80 && cp < 0xa0);
        if (!control && cp != '\\') {
            if (o + k >= n)
                break;
            memcpy(out + o, s + i, k);
            o += k;
            i += k;
        } else if (cp == '\\' && k == 1) {
            if (o + 2 >= n)
                break;
            out[o++] = '\\';
            out[o++] = '\\';
            i++;
        } else {
            /* one byte at a time: a C1 control's two bytes become two escapes */
            if (o + 4 >= n)
                break;
            out[o++] = '\\';
            out[o++] = 'x';
            out[o++] = hex[s[i] >> 4];
            out[o++] = hex[s[i] & 15];
            i++;
        }
    }
    out[o] = '\0';
    return out;
}

char *umb_escape_inplace(char *buf, size_t n)
{
    if (!buf || n == 0)
        return buf;
    const size_t len = strnlen(buf, n - 1);
    char *copy = malloc(len + 1);
    if (!copy) {
        /* no room to work: drop what is not plain printable ASCII rather than print it raw */
        for (size_t i = 0; i < len; i++)
            if ((unsigned char)buf[i] < 0x20 || (unsigned char)buf[i] >= 0x7f)
                buf[i] = '?';
        buf[len] = '\0';
        return buf;
    }
    memcpy(copy, buf, len);
    umb_escape(buf, n, copy, len);
    free(copy);
    return buf;
}
