/* ini_edit.c - set keys in INI text by editing it line by line (design.h,
 * vc_design_edit_ini): the one INI editor of the project.
 *
 * The text is never re-generated, so every comment, blank line and key order stays as
 * the user wrote it. A key is recognised as inih reads it: `name = value` or
 * `name : value` inside `[section]`, comments starting with `;` or `#`, inline
 * comments after ` ;`. A key already present is replaced in place (its indentation
 * and spelling kept, its old inline comment replaced by the note, since it described
 * the old value); a missing key goes after the last key line of its section (or right
 * after the section header); a missing section is appended. */
#include "core/design.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Growing output buffer. */
typedef struct {
    char *s;
    size_t len, cap;
    int bad;
} sbuf;

static void put(sbuf *b, const char *s, size_t n)
{
    if (b->bad)
        return;
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (b->len + n + 1 > cap)
            cap *= 2;
        char *t = realloc(b->s, cap);
        if (!t) {
            b->bad = 1;
            return;
        }
        b->s = t;
        b->cap = cap;
    }
    memcpy(b->s + b->len, s, n);
    b->len += n;
    b->s[b->len] = '\0';
}

static void puts_(sbuf *b, const char *s)
{
    put(b, s, strlen(s));
}

static int same_word(const char *a, size_t na, const char *b, size_t nb)
{
    if (na != nb)
        return 0;
    for (size_t i = 0; i < na; i++)
        if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i]))
            return 0;
    return 1;
}

/* Split "section.key". */
static void split_key(const char *k, const char **sec, size_t *ns, const char **name, size_t *nn)
{
    const char *dot = strchr(k, '.');
    *sec = k;
    *ns = dot ? (size_t)(dot - k) : 0;
    *name = dot ? dot + 1 : k;
    *nn = strlen(*name);
}

static void put_key_line(sbuf *b, const char *indent, size_t ni, const char *name, size_t nn,
                         const char *val, const char *note)
{
    put(b, indent, ni);
    put(b, name, nn);
    puts_(b, " = ");
    puts_(b, val);
    if (note && *note) {
        puts_(b, " ; ");
        puts_(b, note);
    }
    puts_(b, "\n");
}

char *vc_design_edit_ini(const char *text, int n, const char *const *keys,
                         const char *const *values, const char *note)
{
    enum { MAXK = VC_INI_EDIT_MAX };
    if (n < 0 || n > MAXK)
        return NULL;
    int done[MAXK] = {0};
    /* Pass 1: for each key, the line after which a missing key is inserted (-1: no
     * section). Lines are counted from 0. */
    int insert_after[MAXK];
    for (int k = 0; k < n; k++)
        insert_after[k] = -1;
    const char *sec = NULL;
    size_t nsec = 0;
    int line = 0, first_sec[MAXK];
    for (int k = 0; k < n; k++)
        first_sec[k] = 0;
    for (const char *p = text; *p; line++) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        const char *q = p;
        while (q < p + len && isspace((unsigned char)*q))
            q++;
        if (q < p + len && *q == '[') {
            const char *end = memchr(q, ']', (size_t)(p + len - q));
            sec = q + 1;
            nsec = end ? (size_t)(end - q - 1) : 0;
            for (int k = 0; k < n; k++) {
                const char *ks, *kn;
                size_t nks, nkn;
                split_key(keys[k], &ks, &nks, &kn, &nkn);
                if (same_word(sec, nsec, ks, nks) && !first_sec[k]) {
                    first_sec[k] = 1;
                    insert_after[k] = line;
                } else if (first_sec[k] == 1 && !same_word(sec, nsec, ks, nks)) {
                    first_sec[k] = 2; /* the first occurrence has ended */
                }
            }
        } else if (q < p + len && *q != ';' && *q != '#' && sec) {
            for (int k = 0; k < n; k++) {
                const char *ks, *kn;
                size_t nks, nkn;
                split_key(keys[k], &ks, &nks, &kn, &nkn);
                if (first_sec[k] == 1 && same_word(sec, nsec, ks, nks))
                    insert_after[k] = line;
            }
        }
        p = e ? e + 1 : p + len;
    }
    /* Pass 2: copy, replacing and inserting. */
    sbuf b = {0};
    sec = NULL;
    nsec = 0;
    line = 0;
    const char *p = text;
    for (; *p; line++) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        const char *q = p;
        while (q < p + len && isspace((unsigned char)*q))
            q++;
        int replaced = 0;
        if (q < p + len && *q == '[') {
            const char *end = memchr(q, ']', (size_t)(p + len - q));
            sec = q + 1;
            nsec = end ? (size_t)(end - q - 1) : 0;
        } else if (q < p + len && *q != ';' && *q != '#' && sec) {
            const char *eq = q;
            while (eq < p + len && *eq != '=' && *eq != ':')
                eq++;
            const char *ke = eq;
            while (ke > q && isspace((unsigned char)ke[-1]))
                ke--;
            for (int k = 0; k < n && eq < p + len; k++) {
                const char *ks, *kn;
                size_t nks, nkn;
                split_key(keys[k], &ks, &nks, &kn, &nkn);
                if (same_word(sec, nsec, ks, nks) && same_word(q, (size_t)(ke - q), kn, nkn)) {
                    put_key_line(&b, p, (size_t)(q - p), q, (size_t)(ke - q), values[k], note);
                    done[k] = 1;
                    replaced = 1;
                    break;
                }
            }
        }
        if (!replaced) {
            put(&b, p, len);
            puts_(&b, "\n");
        }
        for (int k = 0; k < n; k++) {
            if (insert_after[k] != line || done[k])
                continue;
            /* only if the key does not appear later in the same section */
            int later = 0;
            const char *ks, *kn;
            size_t nks, nkn;
            split_key(keys[k], &ks, &nks, &kn, &nkn);
            const char *r2 = e ? e + 1 : p + len;
            while (*r2) {
                const char *e2 = strchr(r2, '\n');
                size_t l2 = e2 ? (size_t)(e2 - r2) : strlen(r2);
                const char *q2 = r2;
                while (q2 < r2 + l2 && isspace((unsigned char)*q2))
                    q2++;
                if (q2 < r2 + l2 && *q2 == '[')
                    break;
                const char *k2 = q2;
                while (k2 < r2 + l2 && *k2 != '=' && *k2 != ':' && !isspace((unsigned char)*k2))
                    k2++;
                if (same_word(q2, (size_t)(k2 - q2), kn, nkn))
                    later = 1;
                r2 = e2 ? e2 + 1 : r2 + l2;
            }
            if (!later) {
                put_key_line(&b, "", 0, kn, nkn, values[k], note);
                done[k] = 1;
            }
        }
        p = e ? e + 1 : p + len;
    }
    /* Missing sections, appended in key order. */
    for (int k = 0; k < n; k++) {
        if (done[k])
            continue;
        const char *ks, *kn;
        size_t nks, nkn;
        split_key(keys[k], &ks, &nks, &kn, &nkn);
        puts_(&b, "\n[");
        put(&b, ks, nks);
        puts_(&b, "]\n");
        for (int k2 = k; k2 < n; k2++) {
            const char *s2, *n2;
            size_t ns2, nn2;
            split_key(keys[k2], &s2, &ns2, &n2, &nn2);
            if (!done[k2] && same_word(s2, ns2, ks, nks)) {
                put_key_line(&b, "", 0, n2, nn2, values[k2], note);
                done[k2] = 1;
            }
        }
    }
    if (b.bad) {
        free(b.s);
        return NULL;
    }
    if (!b.s)
        return calloc(1, 1);
    return b.s;
}
