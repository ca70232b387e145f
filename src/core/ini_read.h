/* ini_read.h - INI text handed to inih (DESIGN.md: the INI library) line by line with
 * no line-length limit: Debian's inih reads a line into a 200-byte buffer and parses
 * the rest of a longer line as a line of its own (a comment's tail becoming a key).
 * This reader gives inih a blank line for a comment line of any length and, for a
 * longer `name = value` line, `name = ` and a marker; the handler gets the real value
 * back from vc_ini_value. It also counts lines (Debian's inih does not tell the
 * handler), so the handler knows the line it is called for. */
#ifndef VC_CORE_INI_READ_H
#define VC_CORE_INI_READ_H

#include <stddef.h>

typedef struct {
    const char *p;   /* the text not handed over yet */
    int line;        /* the line last handed over (1-based; 0 before the first) */
    int too_long;    /* the first line inih cannot take (a header or name that long; 0: none) */
    const char *val; /* the last long line's value text (after '='), or NULL */
    size_t val_len;
    char *buf;       /* the value vc_ini_value returned last (malloc'd) */
} vc_ini_read;

/* Start reading `text` (NUL-terminated; kept by the caller). */
void vc_ini_read_init(vc_ini_read *r, const char *text);
/* inih's ini_reader (stream: a vc_ini_read). */
char *vc_ini_read_line(char *str, int num, void *stream);
/* The value the handler should see for the `value` inih gave it: the same pointer,
 * or for a long line the whole value (inline ';' comment and blanks removed, as inih
 * does); NULL when out of memory. Valid until the next call. */
const char *vc_ini_value(vc_ini_read *r, const char *value);
void vc_ini_read_free(vc_ini_read *r);

#endif
