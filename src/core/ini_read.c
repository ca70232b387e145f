/* ini_read.c - inih's line reader without a line-length limit (core/ini_read.h). */
#include "core/ini_read.h"

#include <stdlib.h>
#include <string.h>

/* \001 cannot be in a checked text (core/fileio.h vc_text_check refuses control
 * characters), so it marks a value that is held here. */
#define LONG_MARK "\001"

void vc_ini_read_init(vc_ini_read *r, const char *text)
{
    memset(r, 0, sizeof *r);
    r->p = text;
}

static int blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

char *vc_ini_read_line(char *str, int num, void *stream)
{
    vc_ini_read *r = stream;
    if (!r->p || !*r->p)
        return NULL;
    const char *s = r->p, *e = strchr(s, '\n');
    size_t len = e ? (size_t)(e - s) : strlen(s);
    r->p = s + len + (e ? 1 : 0);
    r->line++;
    r->val = NULL;
    if (len + 2 <= (size_t)num) { /* fits with its '\n' */
        memcpy(str, s, len);
        str[len] = '\n';
        str[len + 1] = '\0';
        return str;
    }
    const char *q = s;
    while (q < s + len && blank(*q))
        q++;
    if (*q == ';' || *q == '#') { /* a comment line of any length */
        strcpy(str, "\n");
        return str;
    }
    const char *eq = memchr(q, '=', (size_t)(s + len - q));
    const char *colon = memchr(q, ':', (size_t)(s + len - q)); /* inih's other separator */
    if (colon && (!eq || colon < eq))
        eq = colon;
    if (!eq || *q == '[' || (size_t)(eq - q) + sizeof " = " LONG_MARK "\n" > (size_t)num) {
        if (!r->too_long)
            r->too_long = r->line;
        strcpy(str, "\n");
        return str;
    }
    size_t nl = (size_t)(eq - q);
    memcpy(str, q, nl);
    strcpy(str + nl, " = " LONG_MARK "\n");
    r->val = eq + 1;
    r->val_len = (size_t)(s + len - eq - 1);
    return str;
}

const char *vc_ini_value(vc_ini_read *r, const char *value)
{
    if (!r->val || strcmp(value, LONG_MARK) != 0)
        return value;
    free(r->buf);
    r->buf = malloc(r->val_len + 1);
    if (!r->buf)
        return NULL;
    memcpy(r->buf, r->val, r->val_len);
    r->buf[r->val_len] = '\0';
    /* as inih: an inline comment starts at a ';' after a blank; blanks trimmed */
    for (char *c = r->buf; *c; c++)
        if (*c == ';' && c > r->buf && blank(c[-1])) {
            *c = '\0';
            break;
        }
    size_t n = strlen(r->buf);
    while (n && blank(r->buf[n - 1]))
        r->buf[--n] = '\0';
    char *b = r->buf;
    while (blank(*b))
        b++;
    memmove(r->buf, b, strlen(b) + 1);
    return r->buf;
}

void vc_ini_read_free(vc_ini_read *r)
{
    free(r->buf);
    r->buf = NULL;
}
