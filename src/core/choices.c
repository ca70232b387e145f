/* choices.c - names and parsing of the design's choices (see choices.h). */
#include "core/choices.h"

#include <string.h>

int vc_choice_find(const char *const *names, int n, const char *word)
{
    for (int i = 0; i < n; i++)
        if (strcmp(names[i], word) == 0)
            return i;
    return -1;
}

vc_status vc_choice_parse(const char *what, const char *const *names, int n, const char *word,
                          int *out, vc_error *err)
{
    int i = vc_choice_find(names, n, word);
    if (i >= 0) {
        *out = i;
        return VC_OK;
    }
    char all[160] = ""; /* "a, b or c" */
    for (int k = 0; k < n; k++) {
        const char *sep = k == 0 ? "" : (k == n - 1 ? " or " : ", ");
        if (strlen(all) + strlen(sep) + strlen(names[k]) < sizeof all)
            strcat(strcat(all, sep), names[k]);
    }
    return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s: '%s' is not %s", what, word, all);
}

const char *vc_choice_str(const char *const *names, int n, int v)
{
    /* "?" out of range: a corrupted value, never a user's word */
    return v >= 0 && v < n ? names[v] : "?";
}

/* The _str and _parse of one choice from its X-macro list: the names in value order,
 * the generic lookup and parser above, the enum type at the edge. what names the key
 * or option in the parser's message. */
#define DEFINE_CHOICE(type, fn, what, LIST)                                                 \
    static const char *const fn##_names[] = {LIST(VC_CHOICE_STR)};                         \
    enum { fn##_n = (int)(sizeof fn##_names / sizeof fn##_names[0]) };                      \
    const char *fn##_str(type v)                                                            \
    {                                                                                       \
        return vc_choice_str(fn##_names, fn##_n, (int)v);                                   \
    }                                                                                       \
    vc_status fn##_parse(const char *s, type *out, vc_error *err)                           \
    {                                                                                       \
        int i = 0;                                                                          \
        vc_status st = vc_choice_parse(what, fn##_names, fn##_n, s, &i, err);               \
        if (st == VC_OK)                                                                    \
            *out = (type)i;                                                                 \
        return st;                                                                          \
    }

DEFINE_CHOICE(vc_b_formula, vc_b_formula, "magnet.b_formula", VC_B_FORMULA_LIST)
DEFINE_CHOICE(vc_fem_outer, vc_fem_outer, "fem.outer", VC_FEM_OUTER_LIST)
DEFINE_CHOICE(vc_optimizer, vc_optimizer, "--optimizer", VC_OPTIMIZER_LIST)
DEFINE_CHOICE(vc_field, vc_field, "--field", VC_FIELD_LIST)
