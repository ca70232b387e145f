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

#define N_OF(a) ((int)(sizeof a / sizeof a[0]))
/* name of value v, "?" out of range (a corrupted value, never a user's word) */
#define NAME_OF(names, v) ((int)(v) >= 0 && (int)(v) < N_OF(names) ? names[(int)(v)] : "?")

static const char *const B_FORMULA[] = {VC_B_FORMULA_LIST(VC_CHOICE_STR)};
static const char *const FEM_OUTER[] = {VC_FEM_OUTER_LIST(VC_CHOICE_STR)};
static const char *const OPTIMIZER[] = {VC_OPTIMIZER_LIST(VC_CHOICE_STR)};
static const char *const FIELD[] = {VC_FIELD_LIST(VC_CHOICE_STR)};

const char *vc_b_formula_str(vc_b_formula f)
{
    return NAME_OF(B_FORMULA, f);
}

vc_status vc_b_formula_parse(const char *s, vc_b_formula *out, vc_error *err)
{
    int i = 0;
    vc_status st = vc_choice_parse("magnet.b_formula", B_FORMULA, N_OF(B_FORMULA), s, &i, err);
    if (st == VC_OK)
        *out = (vc_b_formula)i;
    return st;
}

const char *vc_fem_outer_str(vc_fem_outer o)
{
    return NAME_OF(FEM_OUTER, o);
}

vc_status vc_fem_outer_parse(const char *s, vc_fem_outer *out, vc_error *err)
{
    int i = 0;
    vc_status st = vc_choice_parse("fem.outer", FEM_OUTER, N_OF(FEM_OUTER), s, &i, err);
    if (st == VC_OK)
        *out = (vc_fem_outer)i;
    return st;
}

const char *vc_optimizer_str(vc_optimizer o)
{
    return NAME_OF(OPTIMIZER, o);
}

vc_status vc_optimizer_parse(const char *s, vc_optimizer *out, vc_error *err)
{
    int i = 0;
    vc_status st = vc_choice_parse("--optimizer", OPTIMIZER, N_OF(OPTIMIZER), s, &i, err);
    if (st == VC_OK)
        *out = (vc_optimizer)i;
    return st;
}

const char *vc_field_str(vc_field f)
{
    return NAME_OF(FIELD, f);
}

vc_status vc_field_parse(const char *s, vc_field *out, vc_error *err)
{
    int i = 0;
    vc_status st = vc_choice_parse("--field", FIELD, N_OF(FIELD), s, &i, err);
    if (st == VC_OK)
        *out = (vc_field)i;
    return st;
}
