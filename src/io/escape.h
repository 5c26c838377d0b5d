/*
 * escape.h - quoting bytes that came from a file (or a library that read one) in a message.
 *
 * A channel name, an attribute, a YAML value or a library's error text is the file author's
 * text: printed raw, an escape sequence in it would drive the user's terminal (set its title,
 * move the cursor, hide what follows). Every message that quotes such text passes it through
 * umb_escape first.
 */
#ifndef UMBRA_ESCAPE_H
#define UMBRA_ESCAPE_H

#include <stddef.h>

/* Copies in[0..len) to out as printable text: valid UTF-8 (code points other than C0/C1
 * controls and DEL) is kept, a backslash becomes "\\", and every other byte becomes "\xNN".
 * len = (size_t)-1 means strlen(in). The result is always NUL-terminated (when n > 0) and cut
 * short, never in the middle of an escape or a character, when out is too small. Returns out. */
char *umb_escape(char *out, size_t n, const char *in, size_t len);

/* In-place variant for a NUL-terminated message buffer of capacity n. */
char *umb_escape_inplace(char *buf, size_t n);

#endif
