/* fit_update.c - write fitted values back into a copy of a design file's text: the
 * values formatted in the design's units, the text edited by core's one INI editor
 * (vc_design_edit_ini, which keeps every comment, blank line and key order). */
#include "fit/fit_int.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/design.h"
#include "core/units.h"

/* Both the plant (the actuator as built, what `transient` simulates) and the
 * controller's beliefs (what `firmware` writes and the eq. 9 law uses) take the
 * measured value: after characterisation the firmware should use what was measured
 * (paper 3.1, Table 2), and the transient check then shows the built system. */
static int add_pair(const char *name, double v, const char *keys[], double values[], int n)
{
    static const char *const plant[3] = {"plant.kf", "plant.r", "plant.l"};
    static const char *const ctl[3] = {"control.kf", "control.r", "control.l"};
    int k = strcmp(name, "kf") == 0 ? 0 : strcmp(name, "r") == 0 ? 1 : 2;
    keys[n] = plant[k];
    values[n++] = v;
    keys[n] = ctl[k];
    values[n++] = v;
    return n;
}

int vc_fit_design_keys(const vc_fit_result *r, const char *keys[VC_FIT_MAX_DESIGN_KEYS],
                       double values[VC_FIT_MAX_DESIGN_KEYS])
{
    int n = 0;
    const vc_fit_param *p;
    if (!r)
        return 0;
    switch (r->kind) {
    case VC_FIT_KF:
        if ((p = vc_fit_param_get(r, "Kf")))
            n = add_pair("kf", p->value, keys, values, n);
        break;
    case VC_FIT_R:
        p = vc_fit_param_get(r, "R_20degC");
        if (!p)
            p = vc_fit_param_get(r, "R");
        if (p)
            n = add_pair("r", p->value, keys, values, n);
        break;
    case VC_FIT_L:
        if ((p = vc_fit_param_get(r, "L")))
            n = add_pair("l", p->value, keys, values, n);
        break;
    case VC_FIT_DYNAMIC: {
        static const char *const names[3] = {"R", "L", "Kf"};
        static const char *const dkeys[3] = {"r", "l", "kf"};
        for (int i = 0; i < 3; i++)
            if ((p = vc_fit_param_get(r, names[i])))
                n = add_pair(dkeys[i], p->value, keys, values, n);
        break;
    }
    case VC_FIT_HALL:
        /* the measured map of eq. 2 (fit_shape.c): what the firmware header uses */
        if ((p = vc_fit_param_get(r, "k")) && p->value > 0) {
            keys[n] = "sensors.hall_k";
            values[n++] = p->value;
            if ((p = vc_fit_param_get(r, "x0"))) {
                keys[n] = "sensors.hall_x0";
                values[n++] = p->value;
            }
        }
        break;
    case VC_FIT_KFX: /* a table, not a number: plant.kfx names a file (app_fit.c) */
    case VC_FIT_KIND_COUNT_: break;
    }
    return n;
}

void vc_fit_update_path(const char *design, char *buf, int size)
{
    size_t len = strlen(design);
    static const char fitted[] = ".fitted.ini";
    if (len >= sizeof fitted - 1 && strcmp(design + len - (sizeof fitted - 1), fitted) == 0) {
        snprintf(buf, (size_t)size, "%s", design);
        return;
    }
    const char *slash = strrchr(design, '/');
    const char *dot = strrchr(design, '.');
    if (dot && (!slash || dot > slash) && strcmp(dot, ".ini") == 0)
        len = (size_t)(dot - design);
    snprintf(buf, (size_t)size, "%.*s.fitted.ini", (int)len, design);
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

static void format_value(const char *key, double v, char *buf, int size)
{
    const char *dot = strchr(key, '.');
    const char *name = dot ? dot + 1 : key;
    size_t nn = strlen(name);
    const char *unit = NULL;
    if (same_word(name, nn, "kf", 2))
        unit = "N/A";
    else if (same_word(name, nn, "r", 1))
        unit = "ohm";
    else if (same_word(name, nn, "l", 1))
        unit = "mH";
    else if (same_word(name, nn, "hall_x0", 7))
        unit = "mm";
    if (unit)
        vc_units_format(v, unit, buf, size);
    else
        snprintf(buf, (size_t)size, "%.6g", v);
}

char *vc_fit_update_ini(const char *text, int n, const char *const *keys, const double *values,
                        const char *note)
{
    enum { MAXK = 8 };
    if (n < 0 || n > MAXK)
        return NULL;
    char val[MAXK][64];
    const char *vals[MAXK];
    for (int k = 0; k < n; k++) {
        format_value(keys[k], values[k], val[k], sizeof val[k]);
        vals[k] = val[k];
    }
    return vc_design_edit_ini(text, n, keys, vals, note);
}

/* Trim [a, b) of spaces. */
static void span_trim(const char **a, const char **b)
{
    while (*a < *b && (**a == ' ' || **a == '\t'))
        (*a)++;
    while (*b > *a && ((*b)[-1] == ' ' || (*b)[-1] == '\t' || (*b)[-1] == '\r'))
        (*b)--;
}

int vc_fit_ini_lookup(const char *text, const char *key, char *value, int vsize, char *note,
                      int nsize)
{
    const char *dot = strchr(key, '.');
    if (!text || !dot)
        return 0;
    size_t ns = (size_t)(dot - key), nk = strlen(dot + 1);
    int in = 0, found = 0;
    for (const char *p = text; *p && !found;) {
        const char *e = strchr(p, '\n');
        if (!e)
            e = p + strlen(p);
        const char *a = p, *b = e;
        span_trim(&a, &b);
        if (a < b && *a == '[') {
            const char *c = memchr(a, ']', (size_t)(b - a));
            const char *s0 = a + 1, *s1 = c ? c : b;
            span_trim(&s0, &s1);
            in = same_word(s0, (size_t)(s1 - s0), key, ns);
        } else if (in && a < b && *a != ';' && *a != '#') {
            const char *eq = memchr(a, '=', (size_t)(b - a));
            const char *k1 = eq ? eq : a;
            span_trim(&a, &k1);
            if (eq && same_word(a, (size_t)(k1 - a), dot + 1, nk)) {
                const char *v0 = eq + 1, *v1 = b, *c0 = NULL;
                for (const char *q = v0; q < b; q++)
                    if ((*q == ';' || *q == '#') && (q == v0 || q[-1] == ' ' || q[-1] == '\t')) {
                        c0 = q;
                        break;
                    }
                if (c0)
                    v1 = c0;
                span_trim(&v0, &v1);
                snprintf(value, (size_t)vsize, "%.*s", (int)(v1 - v0), v0);
                const char *n0 = c0 ? c0 + 1 : b, *n1 = b;
                span_trim(&n0, &n1);
                snprintf(note, (size_t)nsize, "%.*s", (int)(n1 - n0), n0);
                found = 1;
            }
        }
        p = *e ? e + 1 : e;
    }
    return found;
}
