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

/* One line of the text: [p, p + len), q its first non-blank, next the line after it. */
typedef struct {
    const char *p, *q, *next;
    size_t len;
} ini_line;

static void line_at(const char *p, ini_line *l)
{
    const char *e = strchr(p, '\n');
    l->p = p;
    l->len = e ? (size_t)(e - p) : strlen(p);
    l->q = p;
    while (l->q < p + l->len && isspace((unsigned char)*l->q))
        l->q++;
    l->next = e ? e + 1 : p + l->len;
}

enum { LINE_OTHER, LINE_SECTION, LINE_KEY };

/* A [section] header (sets *sec, *nsec), a key line inside a section (not blank, not a
 * comment), or another line. */
static int line_kind(const ini_line *l, const char **sec, size_t *nsec)
{
    const char *end = l->p + l->len;
    if (l->q < end && *l->q == '[') {
        const char *rb = memchr(l->q, ']', (size_t)(end - l->q));
        *sec = l->q + 1;
        *nsec = rb ? (size_t)(rb - l->q - 1) : 0;
        return LINE_SECTION;
    }
    return l->q < end && *l->q != ';' && *l->q != '#' && *sec ? LINE_KEY : LINE_OTHER;
}

/* Whether key line l names kn (as inih reads the name: up to '=' or ':', blanks cut). */
static int line_names(const ini_line *l, const char *kn, size_t nkn)
{
    const char *q = l->q, *end = l->p + l->len, *eq = q;
    while (eq < end && *eq != '=' && *eq != ':')
        eq++;
    while (eq > q && isspace((unsigned char)eq[-1]))
        eq--;
    return same_word(q, (size_t)(eq - q), kn, nkn);
}

/* Pass 1: for each key, the line (from 0) after which it goes when missing: the last
 * key line of the first occurrence of its section, or the header; -1: no section. */
static void insert_points(const char *text, int n, const char *const *keys, int *insert_after)
{
    int first_sec[VC_INI_EDIT_MAX]; /* 0 not seen, 1 inside, 2 its first occurrence ended */
    int present[VC_INI_EDIT_MAX];   /* the key is in some occurrence of its section */
    for (int k = 0; k < n; k++) {
        insert_after[k] = -1;
        first_sec[k] = present[k] = 0;
    }
    const char *sec = NULL;
    size_t nsec = 0;
    ini_line l;
    for (int line = 0; *text; line++, text = l.next) {
        line_at(text, &l);
        int kind = line_kind(&l, &sec, &nsec);
        if (kind == LINE_OTHER)
            continue;
        for (int k = 0; k < n; k++) {
            const char *ks, *kn;
            size_t nks, nkn;
            split_key(keys[k], &ks, &nks, &kn, &nkn);
            int here = same_word(sec, nsec, ks, nks);
            if (kind == LINE_KEY) {
                if (here && line_names(&l, kn, nkn))
                    present[k] = 1;
                if (first_sec[k] == 1 && here)
                    insert_after[k] = line;
            } else if (here && !first_sec[k]) {
                first_sec[k] = 1;
                insert_after[k] = line;
            } else if (first_sec[k] == 1 && !here) {
                first_sec[k] = 2;
            }
        }
    }
    /* a section repeated: a key written in a later occurrence is edited where it is
     * (issue 27), never inserted in the first as well (inih would see it twice) */
    for (int k = 0; k < n; k++)
        if (present[k])
            insert_after[k] = -1;
}

/* Whether a key line named kn follows from r up to the next section header. */
static int key_later(const char *r, const char *kn, size_t nkn)
{
    ini_line l;
    for (; *r; r = l.next) {
        line_at(r, &l);
        if (l.q < l.p + l.len && *l.q == '[')
            return 0;
        const char *k2 = l.q;
        while (k2 < l.p + l.len && *k2 != '=' && *k2 != ':' && !isspace((unsigned char)*k2))
            k2++;
        if (same_word(l.q, (size_t)(k2 - l.q), kn, nkn))
            return 1;
    }
    return 0;
}

/* The edit's inputs and what it has written so far. */
typedef struct {
    int n;
    const char *const *keys, *const *values;
    const char *note;
    int done[VC_INI_EDIT_MAX];
    sbuf b;
} ini_edit;

/* A key line of section sec that names one of the keys: rewritten with the new value
 * (its indentation and spelling kept). Returns whether it was. */
static int replace_key(ini_edit *ed, const ini_line *l, const char *sec, size_t nsec)
{
    const char *q = l->q, *end = l->p + l->len;
    const char *eq = q;
    while (eq < end && *eq != '=' && *eq != ':')
        eq++;
    const char *ke = eq;
    while (ke > q && isspace((unsigned char)ke[-1]))
        ke--;
    for (int k = 0; k < ed->n && eq < end; k++) {
        const char *ks, *kn;
        size_t nks, nkn;
        split_key(ed->keys[k], &ks, &nks, &kn, &nkn);
        if (same_word(sec, nsec, ks, nks) && same_word(q, (size_t)(ke - q), kn, nkn)) {
            put_key_line(&ed->b, l->p, (size_t)(q - l->p), q, (size_t)(ke - q), ed->values[k],
                         ed->note);
            ed->done[k] = 1;
            return 1;
        }
    }
    return 0;
}

/* Pass 2: copy the text, replacing the keys present and inserting a missing one after
 * its insertion line unless it appears later in the same section. */
static void copy_edit(ini_edit *ed, const char *text, const int *insert_after)
{
    const char *sec = NULL;
    size_t nsec = 0;
    ini_line l;
    for (int line = 0; *text; line++, text = l.next) {
        line_at(text, &l);
        int kind = line_kind(&l, &sec, &nsec);
        if (kind != LINE_KEY || !replace_key(ed, &l, sec, nsec)) {
            put(&ed->b, l.p, l.len);
            puts_(&ed->b, "\n");
        }
        for (int k = 0; k < ed->n; k++) {
            if (insert_after[k] != line || ed->done[k])
                continue;
            const char *ks, *kn;
            size_t nks, nkn;
            split_key(ed->keys[k], &ks, &nks, &kn, &nkn);
            if (!key_later(l.next, kn, nkn)) {
                put_key_line(&ed->b, "", 0, kn, nkn, ed->values[k], ed->note);
                ed->done[k] = 1;
            }
        }
    }
}

/* The keys still missing: their sections appended, in key order. */
static void append_sections(ini_edit *ed)
{
    for (int k = 0; k < ed->n; k++) {
        if (ed->done[k])
            continue;
        const char *ks, *kn;
        size_t nks, nkn;
        split_key(ed->keys[k], &ks, &nks, &kn, &nkn);
        puts_(&ed->b, "\n[");
        put(&ed->b, ks, nks);
        puts_(&ed->b, "]\n");
        for (int k2 = k; k2 < ed->n; k2++) {
            const char *s2, *n2;
            size_t ns2, nn2;
            split_key(ed->keys[k2], &s2, &ns2, &n2, &nn2);
            if (!ed->done[k2] && same_word(s2, ns2, ks, nks)) {
                put_key_line(&ed->b, "", 0, n2, nn2, ed->values[k2], ed->note);
                ed->done[k2] = 1;
            }
        }
    }
}

char *vc_design_edit_ini(const char *text, int n, const char *const *keys,
                         const char *const *values, const char *note)
{
    if (n < 0 || n > VC_INI_EDIT_MAX)
        return NULL;
    ini_edit ed = {.n = n, .keys = keys, .values = values, .note = note};
    int insert_after[VC_INI_EDIT_MAX];
    insert_points(text, n, keys, insert_after);
    copy_edit(&ed, text, insert_after);
    append_sections(&ed);
    if (ed.b.bad) {
        free(ed.b.s);
        return NULL;
    }
    if (!ed.b.s)
        return calloc(1, 1);
    return ed.b.s;
}
