/* fit_record.c - bench records as instruments write them: the lenient CSV reading
 * of core/csv, then each column a fit kind needs found by its canonical name
 * (`i_A`), a unit suffix (`i_mA`), a name with the unit in brackets (`i (mA)`), or
 * a --columns mapping (`i_A=Current`, `i_A="Current (mA)"`, `i_mA=Current`), and
 * scaled to the canonical unit (docs/fit.md, "Bench files"). */
#include "fit/fit_int.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/units.h"

/* Columns a kind reads when present (after vc_fit_columns' required ones). */
static const char *const *optional_columns(vc_fit_kind k)
{
    static const char *const r[] = {"T_degC", NULL};
    static const char *const none[] = {NULL};
    return k == VC_FIT_R ? r : none;
}

/* `i_A` -> quantity "i" (length of it) and unit "A". */
static const char *split_name(const char *name, size_t *qlen)
{
    const char *us = strrchr(name, '_');
    if (!us || us == name || !us[1]) {
        *qlen = strlen(name);
        return NULL;
    }
    *qlen = (size_t)(us - name);
    return us + 1;
}

/* A unit in brackets at the end of a column name: "Current (mA)" -> "mA" in buf and
 * the name's length without it in *base. 0 when there is none. */
static int bracket_unit(const char *name, char *buf, size_t size, size_t *base)
{
    size_t n = strlen(name);
    if (n < 3 || (name[n - 1] != ')' && name[n - 1] != ']'))
        return 0;
    char open = name[n - 1] == ')' ? '(' : '[';
    const char *o = strrchr(name, open);
    if (!o || (size_t)(name + n - 1 - (o + 1)) >= size)
        return 0;
    snprintf(buf, size, "%.*s", (int)(name + n - 1 - (o + 1)), o + 1);
    size_t b = (size_t)(o - name);
    while (b > 0 && (name[b - 1] == ' ' || name[b - 1] == '_'))
        b--;
    *base = b;
    return buf[0] != '\0';
}

static int same_ci(const char *a, size_t na, const char *b, size_t nb)
{
    if (na != nb)
        return 0;
    for (size_t i = 0; i < na; i++)
        if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i]))
            return 0;
    return 1;
}

/* Words instruments write for a quantity (matched without case, the unit in
 * brackets or in the units row). */
static const char *const *aliases(const char *q, size_t qlen)
{
    static const struct {
        const char *q;
        const char *const names[6];
    } A[] = {
        {"t", {"time", "timestamp", "elapsed", "elapsed time", "relative time", NULL}},
        {"i", {"current", "coil current", NULL}},
        {"V", {"voltage", "coil voltage", NULL}},
        {"F", {"force", "load", NULL}},
        {"x", {"position", "displacement", "pos", NULL}},
        {"T", {"temperature", "temp", "coil temperature", NULL}},
    };
    for (size_t k = 0; k < sizeof A / sizeof A[0]; k++)
        if (strlen(A[k].q) == qlen && strncmp(A[k].q, q, qlen) == 0)
            return A[k].names;
    return NULL;
}

static int is_time_col(const vc_csv *c, int i)
{
    return c->is_time && c->is_time[i];
}

/* A column named by one of q's words: "Current (mA)", "Force" over "kgf" in the units
 * row, "Timestamp" holding date-times (seconds). *unit "" when it has no unit. */
static int find_alias(const vc_csv *c, const char *q, size_t qlen, vc_dim dim, const char **unit,
                      char *ubuf, size_t usize)
{
    const char *const *al = aliases(q, qlen);
    for (int i = 0; al && i < c->n_cols; i++) {
        const char *nm = c->names[i];
        size_t base = strlen(nm);
        const char *u = bracket_unit(nm, ubuf, usize, &base) ? ubuf : NULL;
        if (!u && c->units && c->units[i] && !is_time_col(c, i))
            u = c->units[i];
        if (!u && is_time_col(c, i) && dim == VC_DIM_TIME)
            u = "s"; /* else resolve() refuses the timestamps in a column of dim */
        int hit = 0;
        for (int k = 0; al[k] && !hit; k++)
            hit = same_ci(nm, base, al[k], strlen(al[k]));
        vc_dim ud;
        double sc, off;
        if (!hit || (u && vc_units_lookup(u, &ud, &sc, &off) && ud != dim))
            continue;
        *unit = u ? u : "";
        return i;
    }
    return -1;
}

/* A source column for quantity q (dimension dim): its index and unit (NULL: the
 * canonical one). Tried in order: the canonical name, q_UNIT, "q (UNIT)", q with a
 * unit in the units row, one of q's words (aliases). */
static int find_auto(const vc_csv *c, const char *canon, const char *q, size_t qlen, vc_dim dim,
                     const char **unit, char *ubuf, size_t usize)
{
    *unit = NULL;
    int i = vc_csv_col(c, canon);
    if (i >= 0)
        return i;
    for (i = 0; i < c->n_cols; i++) {
        const char *nm = c->names[i];
        size_t nq;
        const char *u = split_name(nm, &nq);
        vc_dim ud;
        double sc, off;
        if (u && nq == qlen && strncmp(nm, q, qlen) == 0 && vc_units_lookup(u, &ud, &sc, &off) &&
            ud == dim) {
            *unit = u;
            return i;
        }
        size_t base;
        if (bracket_unit(nm, ubuf, usize, &base) && same_ci(nm, base, q, qlen) &&
            vc_units_lookup(ubuf, &ud, &sc, &off) && ud == dim) {
            *unit = ubuf;
            return i;
        }
    }
    for (i = 0; i < c->n_cols; i++)
        if (strlen(c->names[i]) == qlen && strncmp(c->names[i], q, qlen) == 0 &&
            (is_time_col(c, i) || (c->units && c->units[i]))) {
            *unit = is_time_col(c, i) ? "s" : c->units[i];
            return i;
        }
    return find_alias(c, q, qlen, dim, unit, ubuf, usize);
}

/* One --columns entry: "KEY=NAME" with the name optionally in double quotes. */
typedef struct {
    char key[64];
    char name[128];
} col_map;

enum { MAX_MAP = 8 };

static vc_status parse_map(const char *spec, col_map *m, int *n, vc_error *err)
{
    *n = 0;
    const char *p = spec;
    while (p && *p) {
        while (*p == ' ' || *p == ',')
            p++;
        if (!*p)
            break;
        if (*n == MAX_MAP)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--columns: more than %d entries",
                                MAX_MAP);
        const char *eq = strchr(p, '=');
        if (!eq || eq == p)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                                "--columns: '%s' is not COLUMN=NAME (e.g. i_A=Current)", p);
        size_t kl = (size_t)(eq - p);
        while (kl > 0 && p[kl - 1] == ' ')
            kl--;
        if (kl >= sizeof m[*n].key)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--columns: name too long");
        snprintf(m[*n].key, sizeof m[*n].key, "%.*s", (int)kl, p);
        p = eq + 1;
        while (*p == ' ')
            p++;
        const char *end;
        size_t nl;
        if (*p == '"') {
            end = strchr(p + 1, '"');
            if (!end)
                return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--columns: unclosed quote");
            nl = (size_t)(end - p - 1);
            p++;
            end++;
        } else {
            end = strchr(p, ',');
            if (!end)
                end = p + strlen(p);
            nl = (size_t)(end - p);
            while (nl > 0 && p[nl - 1] == ' ')
                nl--;
        }
        if (nl == 0 || nl >= sizeof m[*n].name)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                                "--columns: %s= needs a column name of 1..%d characters",
                                m[*n].key, (int)sizeof m[*n].name - 1);
        snprintf(m[*n].name, sizeof m[*n].name, "%.*s", (int)nl, p);
        (*n)++;
        p = end;
    }
    return VC_OK;
}

/* "i_A, F_N" and "Time, CH1, ..." for messages. */
static void list_names(const char *const *a, int n, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < n && a[i]; i++) {
        size_t used = strlen(buf);
        if (used + 1 >= size)
            break;
        snprintf(buf + used, size - used, "%s%s", i ? ", " : "", a[i]);
    }
}

static vc_status missing(vc_fit_kind k, const vc_csv *c, const char *what, vc_error *err)
{
    const char *const *need = vc_fit_columns(k);
    int nn = 0;
    while (need[nn])
        nn++;
    char nb[128], fb[512];
    list_names(need, nn, nb, sizeof nb);
    list_names((const char *const *)c->names, c->n_cols, fb, sizeof fb);
    return vc_error_set(err, VC_ERR_INPUT, c->path, c->header_line,
                        "%s: fit %s needs the columns %s (any order; a unit suffix such as "
                        "i_mA, or --columns i_A=NAME, maps others); the header has: %s",
                        what, vc_fit_kind_str(k), nb, fb);
}

/* Canonical column `canon` from the source: index and unit. */
static vc_status resolve(vc_fit_kind k, const vc_csv *c, const char *canon, const col_map *m,
                         int nm, int optional, int *idx, char *unit, size_t usize, vc_error *err)
{
    size_t qlen;
    const char *cu = split_name(canon, &qlen);
    vc_dim dim;
    double sc, off;
    if (!cu || !vc_units_lookup(cu, &dim, &sc, &off))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "internal: column %s", canon);
    char ubuf[32];
    const char *u = NULL;
    *idx = -1;
    for (int j = 0; j < nm && *idx < 0; j++) {
        size_t kq;
        const char *ku = split_name(m[j].key, &kq);
        if (!ku || kq != qlen || strncmp(m[j].key, canon, qlen) != 0)
            continue;
        *idx = vc_csv_col(c, m[j].name);
        for (int i = 0; i < c->n_cols && *idx < 0; i++)
            if (same_ci(c->names[i], strlen(c->names[i]), m[j].name, strlen(m[j].name)))
                *idx = i;
        if (*idx < 0) {
            char msg[400];
            snprintf(msg, sizeof msg, "--columns %.63s=%.127s: no column '%.127s'", m[j].key,
                     m[j].name, m[j].name);
            return missing(k, c, msg, err);
        }
        size_t base;
        if (strcmp(ku, cu) != 0)
            u = ku; /* i_mA=Current: the source is in mA */
        else if (bracket_unit(c->names[*idx], ubuf, sizeof ubuf, &base))
            u = ubuf;
        else if (is_time_col(c, *idx))
            u = "s";
        else if (c->units && c->units[*idx])
            u = c->units[*idx];
    }
    if (*idx < 0)
        *idx = find_auto(c, canon, canon, qlen, dim, &u, ubuf, sizeof ubuf);
    if (*idx < 0) {
        if (optional)
            return VC_OK;
        char msg[80];
        snprintf(msg, sizeof msg, "no column for %s", canon);
        return missing(k, c, msg, err);
    }
    if (is_time_col(c, *idx) && dim != VC_DIM_TIME)
        return vc_error_set(err, VC_ERR_INPUT, c->path, c->header_line,
                            "column '%s' for %s holds timestamps, not a %s", c->names[*idx],
                            canon, vc_dim_str(dim));
    if (u && !*u)
        return vc_error_set(err, VC_ERR_INPUT, c->path, c->header_line,
                            "column '%s' for %s has no unit: give it in the header (\"%s (%s)\"), "
                            "in a units row, or with --columns %.*s_UNIT=\"%s\"",
                            c->names[*idx], canon, c->names[*idx], cu, (int)qlen, canon,
                            c->names[*idx]);
    vc_dim ud;
    if (u && (!vc_units_lookup(u, &ud, &sc, &off) || ud != dim))
        return vc_error_set(err, VC_ERR_INPUT, c->path, c->units_line ? c->units_line : c->header_line,
                            "column '%s' for %s: unit '%s' is not a %s unit (%s expected)",
                            c->names[*idx], canon, u, vc_dim_str(dim), cu);
    snprintf(unit, usize, "%s", u ? u : cu);
    return VC_OK;
}

vc_status vc_fit_record_read(vc_fit_kind k, const char *path, const vc_fit_record_opts *o,
                             vc_csv **out, vc_error *err)
{
    return vc_fit_record_parse(k, NULL, path, o, out, err);
}

vc_status vc_fit_record_parse(vc_fit_kind k, const char *text, const char *path,
                              const vc_fit_record_opts *o, vc_csv **out, vc_error *err)
{
    *out = NULL;
    const char *const *need = vc_fit_columns(k);
    if (!need)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "unknown fit kind %d", (int)k);
    col_map map[MAX_MAP];
    int nm = 0;
    vc_status st = parse_map(o ? o->columns : NULL, map, &nm, err);
    if (st != VC_OK)
        return st;
    vc_csv_opts co = {.lenient = 1, .sep = o ? o->sep : 0, .header_row = o ? o->header_row : 0};
    vc_csv *src = NULL;
    st = text ? vc_csv_parse_opts(text, path, &co, &src, err)
              : vc_csv_read_opts(path, &co, &src, err);
    if (st != VC_OK)
        return st;
    const char *const *opt = optional_columns(k);
    const char *names[8];
    int idx[8], nc = 0;
    char units[8][32];
    for (int pass = 0; pass < 2 && st == VC_OK; pass++) {
        const char *const *list = pass ? opt : need;
        for (int j = 0; list[j] && st == VC_OK && nc < 8; j++) {
            st = resolve(k, src, list[j], map, nm, pass, &idx[nc], units[nc], sizeof units[nc],
                         err);
            if (st == VC_OK && idx[nc] >= 0)
                names[nc++] = list[j];
        }
    }
    /* every --columns entry must name a column this kind reads */
    for (int j = 0; j < nm && st == VC_OK; j++) {
        size_t kq, cq;
        split_name(map[j].key, &kq);
        int used = 0;
        for (int i = 0; i < nc; i++) {
            split_name(names[i], &cq);
            used |= kq == cq && strncmp(map[j].key, names[i], kq) == 0;
        }
        if (!used) {
            char msg[160];
            snprintf(msg, sizeof msg, "--columns %.63s: not a column of this fit", map[j].key);
            st = missing(k, src, msg, err);
        }
    }
    vc_csv *c = NULL;
    if (st == VC_OK && !(c = calloc(1, sizeof *c)))
        st = vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    if (st == VC_OK) {
        snprintf(c->path, sizeof c->path, "%s", src->path);
        c->header_line = src->header_line;
        c->n_meta = src->n_meta;
        c->sep = src->sep;
        c->n_rows = src->n_rows;
        c->names = calloc((size_t)nc, sizeof *c->names);
        c->data = malloc(sizeof(double) * (size_t)nc * (size_t)(src->n_rows ? src->n_rows : 1));
        c->line = malloc(sizeof(int) * (size_t)(src->n_rows ? src->n_rows : 1));
        if (c->names)
            c->n_cols = nc;
        for (int i = 0; c->names && i < nc; i++)
            c->names[i] = strdup(names[i]);
        int ok = c->names && c->data && c->line;
        for (int i = 0; ok && i < nc; i++)
            ok = c->names[i] != NULL;
        if (!ok)
            st = vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    for (int i = 0; st == VC_OK && i < nc; i++) {
        /* affine both ways (degC has an offset): si = v s + o, canonical = (si - oc) / sc */
        vc_dim d;
        double ss, os, sc, oc;
        size_t q;
        vc_units_lookup(units[i], &d, &ss, &os);
        vc_units_lookup(split_name(names[i], &q), &d, &sc, &oc);
        /* timestamps (date-times, clock times) count from the first row */
        double t0 = is_time_col(src, idx[i]) ? vc_csv_at(src, 0, idx[i]) : 0.0;
        for (int r = 0; r < src->n_rows; r++) {
            double v = ((vc_csv_at(src, r, idx[i]) - t0) * ss + os - oc) / sc;
            if (!isfinite(v)) {
                st = vc_error_set(err, VC_ERR_INPUT, path, src->line[r],
                                  "column '%s': %g %s overflows as %s", src->names[idx[i]],
                                  vc_csv_at(src, r, idx[i]), units[i], names[i]);
                break;
            }
            c->data[(size_t)r * (size_t)nc + (size_t)i] = v;
        }
    }
    if (st == VC_OK)
        memcpy(c->line, src->line, sizeof(int) * (size_t)src->n_rows);
    vc_csv_free(&src);
    if (st != VC_OK) {
        vc_csv_free(&c);
        return st;
    }
    *out = c;
    return VC_OK;
}
