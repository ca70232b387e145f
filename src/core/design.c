/* design.c - loading design files (inih) over the schema's defaults, --set
 * overrides, range checks and formatting of the effective design. */
#include "core/design.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "core/consts.h"
#include "core/csv.h"
#include "core/fileio.h"
#include "core/guard.h"
#include "core/ini_read.h"

const char *vc_origin_str(vc_origin o)
{
    switch (o) {
    case VC_ORIGIN_DEFAULT: return "default";
    case VC_ORIGIN_FILE: return "file";
    case VC_ORIGIN_SET: return "--set";
    case VC_ORIGIN_DERIVED: return "derived";
    }
    return "?";
}

int vc_design_find(const char *section, const char *name)
{
    int n = vc_design_n_keys();
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        if (strcmp(k->section, section) == 0 && strcmp(k->name, name) == 0)
            return i;
    }
    return -1;
}

static int section_known(const char *section)
{
    int n = vc_design_n_keys();
    for (int i = 0; i < n; i++)
        if (strcmp(vc_design_key(i)->section, section) == 0)
            return 1;
    return 0;
}

const char *vc_design_choice(const vc_key *k, int value, char *buf, int size)
{
    const char *p = k->choices ? k->choices : "";
    for (int i = 0; *p; i++) {
        const char *bar = strchr(p, '|');
        int len = bar ? (int)(bar - p) : (int)strlen(p);
        if (i == value) {
            snprintf(buf, (size_t)size, "%.*s", len, p);
            return buf;
        }
        p += len + (bar ? 1 : 0);
    }
    snprintf(buf, (size_t)size, "?");
    return buf;
}

/* The typed choices of vc_design are written through int like the INT keys. */
_Static_assert(sizeof(vc_b_formula) == sizeof(int) && sizeof(vc_fem_outer) == sizeof(int) &&
                   sizeof(vc_optimizer) == sizeof(int) && sizeof(vc_field) == sizeof(int),
               "a design's choices are stored as int");

static int choice_index(const vc_key *k, const char *s)
{
    const char *p = k->choices;
    size_t sl = strlen(s);
    for (int i = 0; *p; i++) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (len == sl && strncmp(p, s, len) == 0)
            return i;
        p += len + (bar ? 1 : 0);
    }
    return -1;
}

static void *field(vc_design *d, const vc_key *k)
{
    return (char *)d + k->offset;
}

static const void *cfield(const vc_design *d, const vc_key *k)
{
    return (const char *)d + k->offset;
}

/* The range as text in the key's display unit, for messages. */
static void range_text(const vc_key *k, char *buf, int size)
{
    char a[64], b[64];
    const char *u = k->type == VC_KEY_QTY ? vc_dim_display_unit(k->dim) : "";
    vc_units_format(k->min, u, a, sizeof a);
    vc_units_format(k->max, u, b, sizeof b);
    snprintf(buf, (size_t)size, "%s%s .. %s%s", k->min_open ? "> " : "", a, b,
             k->max_open ? " (exclusive)" : "");
}

/* Parse `value` for key i into the design; message without location on error. */
static vc_status assign(vc_design_file *df, int i, const char *value, vc_error *err)
{
    const vc_key *k = vc_design_key(i);
    char v[VC_DESIGN_STR];
    while (isspace((unsigned char)*value))
        value++;
    size_t n = strlen(value);
    if (n >= sizeof v)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s: value too long", k->section, k->name);
    memcpy(v, value, n + 1);
    while (n > 0 && isspace((unsigned char)v[n - 1]))
        v[--n] = '\0';
    if (k->type != VC_KEY_STR && n == 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s: empty value", k->section, k->name);
    if (k->auto_word && strcmp(v, k->auto_word) == 0) {
        if (k->type == VC_KEY_INT)
            *(int *)field(&df->d, k) = 0;
        else
            *(double *)field(&df->d, k) = k->auto_nan ? (double)NAN : 0.0;
        snprintf(df->text[i], VC_DESIGN_STR, "%s", v);
        return VC_OK;
    }
    char range[160];
    switch (k->type) {
    case VC_KEY_QTY: {
        double si;
        vc_error e2;
        vc_error_clear(&e2);
        if (vc_units_parse(v, k->dim, &si, &e2) != VC_OK)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s: %s%s%s", k->section, k->name,
                                e2.msg, k->auto_word ? " or " : "",
                                k->auto_word ? k->auto_word : "");
        int lo_bad = k->min_open ? !(si > k->min) : !(si >= k->min);
        int hi_bad = k->max_open ? !(si < k->max) : !(si <= k->max);
        /* A hair of tolerance so "1 mm" meets a 1e-3 bound exactly. */
        if (lo_bad && !k->min_open && fabs(si - k->min) <= 1e-12 * fabs(k->min))
            lo_bad = 0;
        if (hi_bad && !k->max_open && fabs(si - k->max) <= 1e-12 * fabs(k->max))
            hi_bad = 0;
        if (lo_bad || hi_bad) {
            range_text(k, range, sizeof range);
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s = %s is out of range (%s)",
                                k->section, k->name, v, range);
        }
        *(double *)field(&df->d, k) = si;
        break;
    }
    case VC_KEY_INT: {
        char *end;
        long val = strtol(v, &end, 10);
        if (end == v || *end != '\0')
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s: '%s' is not an integer%s%s",
                                k->section, k->name, v, k->auto_word ? " or " : "",
                                k->auto_word ? k->auto_word : "");
        if ((double)val < k->min || (double)val > k->max)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "%s.%s = %s is out of range (%.0f .. %.0f)", k->section, k->name, v,
                                k->min, k->max);
        *(int *)field(&df->d, k) = (int)val;
        break;
    }
    case VC_KEY_STR:
        snprintf((char *)field(&df->d, k), VC_DESIGN_STR, "%s", v);
        break;
    case VC_KEY_ENUM: {
        int c = choice_index(k, v);
        if (c < 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s: '%s' is not one of %s", k->section,
                                k->name, v, k->choices);
        *(int *)field(&df->d, k) = c;
        break;
    }
    }
    snprintf(df->text[i], VC_DESIGN_STR, "%s", v);
    return VC_OK;
}

void vc_design_free(vc_design_file **df)
{
    if (!df || !*df)
        return;
    free((*df)->origin);
    free((*df)->line);
    free((*df)->text);
    free(*df);
    *df = NULL;
}

vc_status vc_design_new(vc_design_file **out, vc_error *err)
{
    *out = NULL;
    int n = vc_design_n_keys();
    vc_design_file *df = calloc(1, sizeof *df);
    if (!df)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    df->origin = calloc((size_t)n, sizeof *df->origin);
    df->line = calloc((size_t)n, sizeof *df->line);
    df->text = calloc((size_t)n, sizeof *df->text);
    if (!df->origin || !df->line || !df->text) {
        vc_design_free(&df);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    }
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        df->origin[i] = VC_ORIGIN_DEFAULT;
        if (!k->def)
            continue;
        vc_status s = assign(df, i, k->def, err);
        if (s != VC_OK) { /* a bad default is a programming error; report it all the same */
            vc_error_prefix(err, "schema default: ");
            vc_design_free(&df);
            return s;
        }
    }
    vc_status s = vc_design_resolve_files(df, err);
    if (s != VC_OK) {
        vc_design_free(&df);
        return s;
    }
    *out = df;
    return VC_OK;
}

/* inih does not report line numbers to the handler in Debian's build and reads a
 * line into 200 bytes: core/ini_read.h hands it the lines (any length) and counts
 * them; the handler runs right after. */
typedef struct {
    vc_ini_read rd;
    vc_design_file *df;
    const char *name;
    vc_error *err;
    vc_status status;
    unsigned char *seen;
} parse_ctx;

static int handler(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *c = user;
    if (c->status != VC_OK)
        return 1; /* keep the first error */
    int line = c->rd.line;
    if (!name) /* a section header alone (inih calls with name NULL when compiled so) */
        return 1;
    if (!(value = vc_ini_value(&c->rd, value))) {
        c->status = vc_error_set(c->err, VC_ERR_NOMEM, c->name, line, "out of memory");
        return 1;
    }
    if (!section_known(section)) {
        c->status = vc_error_set(c->err, VC_ERR_INPUT, c->name, line,
                                 "unknown section [%s] (see `vcoil design schema`)", section);
        return 1;
    }
    int i = vc_design_find(section, name);
    if (i < 0) {
        c->status = vc_error_set(c->err, VC_ERR_INPUT, c->name, line,
                                 "unknown key '%s' in [%s] (see `vcoil design schema`)", name,
                                 section);
        return 1;
    }
    if (c->seen[i]) {
        c->status = vc_error_set(c->err, VC_ERR_INPUT, c->name, line,
                                 "duplicate key %s.%s (first set on line %d)", section, name,
                                 c->df->line[i]);
        return 1;
    }
    vc_status s = assign(c->df, i, value, c->err);
    if (s != VC_OK) {
        snprintf(c->err->file, sizeof c->err->file, "%s", c->name);
        c->err->line = line;
        c->status = s;
        return 1;
    }
    c->seen[i] = 1;
    c->df->origin[i] = VC_ORIGIN_FILE;
    c->df->line[i] = line;
    return 1;
}

vc_status vc_design_parse_string(vc_design_file *df, const char *text, const char *name,
                                 vc_error *err)
{
    vc_error local;
    if (!err)
        err = &local;
    vc_error_clear(err);
    vc_status bs = vc_text_check(text, strlen(text), name, "design", err);
    if (bs != VC_OK)
        return bs;
    parse_ctx c = {{0}, df, name, err, VC_OK, NULL};
    vc_ini_read_init(&c.rd, text);
    c.seen = calloc((size_t)vc_design_n_keys(), 1);
    if (!c.seen)
        return vc_error_set(err, VC_ERR_NOMEM, name, 0, "out of memory");
    /* Sections appear before keys: an empty unknown section is caught by a scan
     * below, since inih only reports sections through their keys. */
    int r = ini_parse_stream(vc_ini_read_line, &c.rd, handler, &c);
    free(c.seen);
    vc_ini_read_free(&c.rd);
    if (c.status != VC_OK)
        return c.status;
    if (c.rd.too_long)
        return vc_error_set(err, VC_ERR_INPUT, name, c.rd.too_long,
                            "a section header or key name longer than inih's %d characters", 199);
    if (r > 0)
        return vc_error_set(err, VC_ERR_INPUT, name, r,
                            "syntax error (expected [section], key = value, or a ; or # comment)");
    if (r < 0)
        return vc_error_set(err, VC_ERR_IO, name, 0, "cannot parse");
    /* Unknown empty sections. */
    int line = 0;
    for (const char *p = text; *p;) {
        line++;
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        const char *q = p;
        while (q < p + len && isspace((unsigned char)*q))
            q++;
        if (q < p + len && *q == '[') {
            const char *close = memchr(q, ']', (size_t)(p + len - q));
            if (close) {
                char sec[64];
                size_t sl = (size_t)(close - q - 1);
                if (sl < sizeof sec) {
                    memcpy(sec, q + 1, sl);
                    sec[sl] = '\0';
                    if (!section_known(sec))
                        return vc_error_set(err, VC_ERR_INPUT, name, line,
                                            "unknown section [%s] (see `vcoil design schema`)", sec);
                }
            }
        }
        p += len + (e ? 1 : 0);
    }
    return VC_OK;
}

vc_status vc_design_set(vc_design_file *df, const char *assignment, int index, vc_error *err)
{
    char buf[VC_DESIGN_STR * 2];
    if (snprintf(buf, sizeof buf, "%s", assignment) >= (int)sizeof buf)
        return vc_error_set(err, VC_ERR_USAGE, "--set", index, "override too long");
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq)
        return vc_error_set(err, VC_ERR_USAGE, "--set", index,
                            "'%s' is not section.key=value", assignment);
    *eq = '\0';
    *dot = '\0';
    char *sec = buf, *name = dot + 1, *value = eq + 1;
    /* trim around the names */
    while (isspace((unsigned char)*sec))
        sec++;
    for (char *t = name + strlen(name); t > name && isspace((unsigned char)t[-1]);)
        *--t = '\0';
    int i = vc_design_find(sec, name);
    if (i < 0)
        return vc_error_set(err, VC_ERR_INPUT, "--set", index, "unknown key %s.%s", sec, name);
    vc_status s = assign(df, i, value, err);
    if (s != VC_OK) {
        snprintf(err->file, sizeof err->file, "--set");
        err->line = index;
        return s;
    }
    df->origin[i] = VC_ORIGIN_SET;
    df->line[i] = index;
    return vc_design_resolve_files(df, err); /* a file key may have changed */
}

/* Point an error at where key i got its value: the design file's line, the --set
 * (its position among the overrides) or, for a default, the design file. */
static vc_status locate(const vc_design_file *df, int i, vc_status s, vc_error *err)
{
    if (err && i >= 0 && df->origin[i] == VC_ORIGIN_SET) {
        snprintf(err->file, sizeof err->file, "--set");
        err->line = df->line[i];
    } else if (err && i >= 0 && df->origin[i] == VC_ORIGIN_DEFAULT) {
        err->line = 0;
    }
    return s;
}

vc_status vc_design_check(const vc_design_file *df, vc_error *err)
{
    int n = vc_design_n_keys();
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        if (!k->def && df->origin[i] == VC_ORIGIN_DEFAULT)
            return vc_error_set(err, VC_ERR_INPUT, df->path, 0, "missing required key %s.%s (%s)",
                                k->section, k->name, k->meaning);
    }
    const vc_design *d = &df->d;
    /* Cross-key rules that make the geometry impossible, reported on the line of
     * the key that a user most likely mistyped. */
    double inner = d->coil.thickness_m + 2 * d->coil.clearance_m;
    if (inner >= d->key.width_m) {
        int i = vc_design_find("coil", "thickness");
        return locate(df, i, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[i],
                            "coil.thickness + 2 coil.clearance = %.6g mm leaves no room for magnets "
                            "in key.width = %.6g mm",
                            inner * 1e3, d->key.width_m * 1e3), err);
    }
    if (d->magnet.thickness_m > 0 && 2 * d->magnet.thickness_m + inner > d->key.width_m * (1 + 1e-12)) {
        int i = vc_design_find("magnet", "thickness");
        return locate(df, i, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[i],
                            "2 magnet.thickness + coil.thickness + 2 coil.clearance = %.6g mm "
                            "exceeds key.width = %.6g mm",
                            (2 * d->magnet.thickness_m + inner) * 1e3, d->key.width_m * 1e3), err);
    }
    if (d->optim.h_b_min_m >= d->optim.h_b_max_m || d->optim.l_b_min_m >= d->optim.l_b_max_m) {
        /* the bound of the violated pair that an override or the file set */
        const char *pair[2] = {"h_b_max", "h_b_min"};
        if (!(d->optim.h_b_min_m >= d->optim.h_b_max_m)) {
            pair[0] = "l_b_max";
            pair[1] = "l_b_min";
        }
        int i = vc_design_find("optim", pair[0]), j = vc_design_find("optim", pair[1]);
        if (df->origin[j] > df->origin[i] || (df->origin[j] == df->origin[i] && df->line[j] > df->line[i]))
            i = j;
        return locate(df, i, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[i],
                            "optim bounds must have min < max (h_b %g..%g mm, l_b %g..%g mm)",
                            d->optim.h_b_min_m * 1e3, d->optim.h_b_max_m * 1e3,
                            d->optim.l_b_min_m * 1e3, d->optim.l_b_max_m * 1e3), err);
    }
    /* Weights of objective = weighted: finite, non-negative, not all zero (the
     * objective would vanish and any point be optimal). */
    if (d->optim.weights[0]) {
        int i = vc_design_find("optim", "weights"), any = 0;
        char buf[VC_DESIGN_STR];
        snprintf(buf, sizeof buf, "%s", d->optim.weights);
        for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
            char *end;
            double w = strtod(tok, &end);
            while (isspace((unsigned char)*end))
                end++;
            if (end == tok || *end || !isfinite(w) || w < 0)
                return locate(df, i, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[i],
                                    "optim.weights: '%s' is not a non-negative number", tok), err);
            any |= w > 0;
        }
        if (!any)
            return locate(df, i, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[i],
                                "optim.weights are all zero: the weighted objective would be 0 "
                                "everywhere (give at least one profile a positive weight)"), err);
    }
    return VC_OK;
}

/* The folder a key's relative path is taken from: the design file's for a value
 * written there, the working directory ("") for a --set on the command line. */
static const char *base_of(const vc_design_file *df, const char *section, const char *name)
{
    int i = vc_design_find(section, name);
    return i >= 0 && df->origin[i] == VC_ORIGIN_SET ? "" : df->d.files.dir;
}

/* Key i took value v (text fmt) from key `from` (design show names the source). */
static void derived(vc_design_file *df, int i, int from, const char *fmt, double v)
{
    df->origin[i] = VC_ORIGIN_DERIVED;
    df->line[i] = from;
    snprintf(df->text[i], VC_DESIGN_STR, fmt, v);
}

/* The grade table's optional columns and the keys they set where the design leaves
 * them at their defaults (a given value is the user's: a measured batch). */
static const struct {
    const char *col, *key, *fmt;
} GRADE_EXTRA[] = {{"HcJ_A_per_m", "hcj", "%.6g A/m"},
                   {"alpha_Br_per_K", "temp_coeff_br", "%.6g 1/K"},
                   {"beta_HcJ_per_K", "temp_coeff_hcj", "%.6g 1/K"}};
enum { N_GRADE_EXTRA = (int)(sizeof GRADE_EXTRA / sizeof GRADE_EXTRA[0]) };

static void grade_extras(vc_design_file *df, const vc_csv *t, int row, int ig)
{
    for (int k = 0; k < N_GRADE_EXTRA; k++) {
        int c = vc_csv_col(t, GRADE_EXTRA[k].col), i = vc_design_find("magnet", GRADE_EXTRA[k].key);
        if (c < 0 || i < 0 || df->origin[i] != VC_ORIGIN_DEFAULT)
            continue;
        double v = vc_csv_at(t, row, c);
        double *field = (double *)((char *)&df->d + vc_design_key(i)->offset);
        *field = v;
        derived(df, i, ig, GRADE_EXTRA[k].fmt, v);
    }
}

/* magnet.grade (N35..N52) is a row of DATA/materials/magnets.csv: it sets magnet.br
 * and magnet.mu_rec where the design leaves them at their defaults, and a value the
 * design gives must agree with it within 3 % (the grade bands of IEC 60404-8-1 are
 * about that wide). An unknown grade is refused, never ignored. */
static vc_status apply_grade(vc_design_file *df, vc_error *err)
{
    vc_design *d = &df->d;
    int ig = vc_design_find("magnet", "grade"), ib = vc_design_find("magnet", "br"),
        im = vc_design_find("magnet", "mu_rec");
    /* a value an earlier grade set is not the user's: a new grade replaces it, and
     * a grade cleared by --set leaves the schema default */
    for (int k = 0; k < 2 + N_GRADE_EXTRA; k++) {
        int i = k == 0 ? ib : k == 1 ? im : vc_design_find("magnet", GRADE_EXTRA[k - 2].key);
        if (df->origin[i] == VC_ORIGIN_DERIVED) {
            vc_status st = assign(df, i, vc_design_key(i)->def, err);
            if (st != VC_OK)
                return st;
            df->origin[i] = VC_ORIGIN_DEFAULT;
            df->line[i] = 0;
        }
    }
    if (!d->magnet.grade[0])
        return VC_OK;
    const char *g = d->magnet.grade;
    if (g[0] == 'N' || g[0] == 'n')
        g++;
    char *end;
    long want = strtol(g, &end, 10);
    if (end == g || *end)
        return locate(df, ig, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[ig],
                                           "magnet.grade '%s' is not a grade name such as N42",
                                           d->magnet.grade), err);
    char path[VC_PATH_MAX];
    vc_csv *t = NULL;
    vc_error e2;
    vc_error_clear(&e2);
    static const char *const cols[3] = {"grade", "Br_T", "mu_rec"};
    int idx[3];
    if (vc_path_join(d->files.data, "materials/magnets.csv", path, sizeof path, &e2) != VC_OK ||
        vc_csv_read(path, &t, &e2) != VC_OK || vc_csv_require(t, cols, 3, idx, &e2) != VC_OK) {
        vc_csv_free(&t);
        if (e2.status == VC_ERR_NOMEM) {
            *err = e2;
            return VC_ERR_NOMEM;
        }
        /* without the table a grade can only stand beside the values it names */
        if (df->origin[ib] != VC_ORIGIN_DEFAULT && df->origin[im] != VC_ORIGIN_DEFAULT)
            return VC_OK;
        return locate(df, ig, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[ig],
                                           "magnet.grade %s needs the grade table (or magnet.br "
                                           "and magnet.mu_rec given): %s",
                                           d->magnet.grade, e2.msg), err);
    }
    int row = -1;
    char known[256] = "";
    for (int r = 0; r < t->n_rows; r++) {
        double gr = vc_csv_at(t, r, idx[0]);
        size_t u = strlen(known);
        snprintf(known + u, sizeof known - u, "%sN%.0f", r ? ", " : "", gr);
        if (gr == (double)want)
            row = r;
    }
    double br = row >= 0 ? vc_csv_at(t, row, idx[1]) : 0, mu = row >= 0 ? vc_csv_at(t, row, idx[2]) : 0;
    if (row >= 0)
        grade_extras(df, t, row, ig);
    vc_csv_free(&t);
    if (row < 0)
        return locate(df, ig, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[ig],
                                           "magnet.grade %s is not in %s (grades: %s; or leave "
                                           "grade empty and give magnet.br)",
                                           d->magnet.grade, path, known), err);
    if (df->origin[ib] == VC_ORIGIN_DEFAULT) {
        d->magnet.br_T = br;
        derived(df, ib, ig, "%.4g T", br);
    } else if (fabs(d->magnet.br_T - br) > 0.03 * br)
        return locate(df, ib, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[ib],
                                           "magnet.br = %.4g T contradicts magnet.grade %s (Br %.4g T "
                                           "in %s): change or remove one of them",
                                           d->magnet.br_T, d->magnet.grade, br, path), err);
    if (df->origin[im] == VC_ORIGIN_DEFAULT) {
        d->magnet.mu_rec = mu;
        derived(df, im, ig, "%.4g", mu);
    }
    return VC_OK;
}

double vc_design_magnet_br(const vc_design *d)
{
    return d->magnet.br_T * (1.0 + d->magnet.temp_coeff_br_per_K * (d->magnet.temperature_K - 293.15));
}

double vc_design_magnet_hcj(const vc_design *d)
{
    double f = 1.0 + d->magnet.temp_coeff_hcj_per_K * (d->magnet.temperature_K - 293.15);
    return d->magnet.hcj_A_per_m * (f > 0.0 ? f : 0.0);
}

double vc_design_magnet_temperature(const vc_design *d, double coil_rise_K)
{
    /* a lumped coupling: the magnets see the fraction k of the coil's rise (their mount and
     * the air between them and the coil form a divider of the coil's heat path) */
    double k = d->thermal.magnet_coupling;
    return d->magnet.temperature_K + (k > 0.0 && coil_rise_K > 0.0 ? k * coil_rise_K : 0.0);
}

vc_status vc_design_resolve_files(vc_design_file *df, vc_error *err)
{
    vc_design *d = &df->d;
    vc_path_dir(df->path, d->files.dir, sizeof d->files.dir);
    if (!d->files.data[0])
        snprintf(d->files.data, sizeof d->files.data, "%s", VC_PATH_DATA_DEFAULT);
    vc_status s = vc_path_data_ref(d->files.data, base_of(df, "iron", "material"), "materials",
                                   d->iron.material, ".csv", d->files.iron, sizeof d->files.iron,
                                   err);
    if (s == VC_OK)
        s = vc_path_data_ref(d->files.data, base_of(df, "wire", "table"), "wires", d->wire.table,
                             ".csv", d->files.wire, sizeof d->files.wire, err);
    if (s == VC_OK)
        s = vc_path_data_ref(d->files.data, d->files.dir, "actions", "grand", ".ini",
                             d->files.action, sizeof d->files.action, err);
    d->files.kfx[0] = '\0';
    if (s == VC_OK && d->plant.kfx[0])
        s = vc_path_join(base_of(df, "plant", "kfx"), d->plant.kfx, d->files.kfx,
                         sizeof d->files.kfx, err);
    if (s == VC_OK)
        s = apply_grade(df, err);
    return s;
}

vc_status vc_design_data_file(const vc_design *d, const char *kind, const char *name,
                              const char *ext, char *out, size_t size, vc_error *err)
{
    return vc_path_data_ref(d->files.data[0] ? d->files.data : VC_PATH_DATA_DEFAULT, d->files.dir,
                            kind, name, ext, out, size, err);
}

vc_status vc_design_path(const vc_design *d, const char *rel, char *out, size_t size,
                         vc_error *err)
{
    return vc_path_join(d->files.dir, rel, out, size, err);
}

int vc_design_profiles(const vc_design_file *df, char (*out)[VC_PATH_MAX], int max, vc_error *err)
{
    const vc_design *d = &df->d;
    const char *base = base_of(df, "optim", "profiles");
    char buf[VC_DESIGN_STR];
    snprintf(buf, sizeof buf, "%s", d->optim.profiles);
    int n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok && n < max;
         tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        vc_status s = strchr(tok, '/') || strstr(tok, ".csv")
                          ? vc_path_join(base, tok, out[n], VC_PATH_MAX, err)
                          : vc_path_join("", tok, out[n], VC_PATH_MAX, err);
        if (s != VC_OK)
            return -1;
        n++;
    }
    return n;
}

vc_status vc_design_load(const char *path, const char *const *sets, int n_sets,
                         vc_design_file **out, vc_error *err)
{
    return vc_design_load_data(path, sets, n_sets, NULL, out, err);
}

/* Rules on the design as the user wrote it (file and --set), not on the in-memory
 * variants a sizing or sweep explores (those change the coil and choose turns). */
static vc_status check_as_given(const vc_design_file *df, vc_error *err)
{
    const vc_design *d = &df->d;
    /* Copper cannot fill more than the window: N pi d^2/4 <= h_b l_b (a 103 %
     * fill is a typo in coil.turns, not a coil). */
    if (d->coil.turns > 0) {
        double cu = d->coil.turns * VC_PI / 4 * d->coil.wire_diameter_m * d->coil.wire_diameter_m;
        double fill = cu / (d->coil.height_m * d->coil.thickness_m);
        if (fill > 1) {
            int i = vc_design_find("coil", "turns");
            return locate(df, i, vc_error_set(err, VC_ERR_INPUT, df->path, df->line[i],
                                "coil.turns = %d of %.4g mm wire need %.4g mm2 of copper: %.0f %% of "
                                "the %.4g x %.4g mm window (at most 100 %%; about 78 %% is the "
                                "densest winding)", d->coil.turns, d->coil.wire_diameter_m * 1e3,
                                cu * 1e6, 100 * fill, d->coil.height_m * 1e3,
                                d->coil.thickness_m * 1e3), err);
        }
    }
    return VC_OK;
}

vc_status vc_design_load_data(const char *path, const char *const *sets, int n_sets,
                              const char *data_dir, vc_design_file **out, vc_error *err)
{
    *out = NULL;
    vc_design_file *df = NULL;
    char *text = NULL;
    vc_status s = vc_design_new(&df, err);
    if (s != VC_OK)
        return s;
    snprintf(df->path, sizeof df->path, "%s", path ? path : "");
    snprintf(df->d.files.data, sizeof df->d.files.data, "%s", data_dir ? data_dir : VC_PATH_DATA_DEFAULT);
    if (path) {
        size_t len = 0;
        s = vc_file_read_text(path, "design", &text, &len, err); /* NULs before the string ends at one */
        if (s != VC_OK)
            goto fail;
        s = vc_design_parse_string(df, text, path, err);
        if (s != VC_OK)
            goto fail;
    }
    for (int i = 0; i < n_sets; i++) {
        s = vc_design_set(df, sets[i], i + 1, err);
        if (s != VC_OK)
            goto fail;
    }
    s = vc_design_resolve_files(df, err);
    if (s == VC_OK)
        s = vc_design_check(df, err);
    if (s == VC_OK)
        s = check_as_given(df, err);
    if (s != VC_OK)
        goto fail;
    /* the files the design names are the command's inputs too, whether it reads
     * them or not (an output never replaces a material or wire table; core/guard.h) */
    const char *named[] = {df->d.files.iron, df->d.files.wire, df->d.files.action, df->d.files.kfx};
    for (size_t k = 0; k < sizeof named / sizeof named[0]; k++)
        if (named[k][0])
            vc_guard_input(named[k]);
    free(text);
    *out = df;
    return VC_OK;
fail:
    free(text);
    vc_design_free(&df);
    return s;
}

const char *vc_design_format(const vc_design_file *df, int i, char *buf, int size)
{
    const vc_key *k = vc_design_key(i);
    const void *f = cfield(&df->d, k);
    switch (k->type) {
    case VC_KEY_QTY: {
        double v = *(const double *)f;
        if (k->auto_word && (k->auto_nan ? isnan(v) : v == 0.0))
            snprintf(buf, (size_t)size, "%s", k->auto_word);
        else if (k->dim == VC_DIM_NONE)
            snprintf(buf, (size_t)size, "%.6g", v);
        else
            vc_units_format(v, vc_dim_display_unit(k->dim), buf, size);
        break;
    }
    case VC_KEY_INT: {
        int v = *(const int *)f;
        if (k->auto_word && v == 0)
            snprintf(buf, (size_t)size, "%s", k->auto_word);
        else
            snprintf(buf, (size_t)size, "%d", v);
        break;
    }
    case VC_KEY_STR:
        snprintf(buf, (size_t)size, "%s", (const char *)f);
        break;
    case VC_KEY_ENUM:
        vc_design_choice(k, *(const int *)f, buf, size);
        break;
    }
    return buf;
}

char *vc_design_to_ini(const vc_design_file *df)
{
    size_t cap = 16384, used = 0;
    char *out = malloc(cap);
    if (!out)
        return NULL;
    out[0] = '\0';
    const char *cur = "";
    int n = vc_design_n_keys();
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        char val[VC_DESIGN_STR + 64], line[VC_DESIGN_STR + 256];
        vc_design_format(df, i, val, sizeof val);
        int len = 0;
        if (strcmp(cur, k->section) != 0) {
            len = snprintf(line, sizeof line, "%s[%s]\n", used ? "\n" : "", k->section);
            cur = k->section;
            if (used + (size_t)len + 1 > cap) {
                char *nb = realloc(out, cap *= 2);
                if (!nb) {
                    free(out);
                    return NULL;
                }
                out = nb;
            }
            memcpy(out + used, line, (size_t)len + 1);
            used += (size_t)len;
        }
        if (k->type == VC_KEY_STR && val[0] == '\0')
            len = snprintf(line, sizeof line, "%s =\n", k->name);
        else
            len = snprintf(line, sizeof line, "%s = %s\n", k->name, val);
        while (used + (size_t)len + 1 > cap) {
            char *nb = realloc(out, cap *= 2);
            if (!nb) {
                free(out);
                return NULL;
            }
            out = nb;
        }
        memcpy(out + used, line, (size_t)len + 1);
        used += (size_t)len;
    }
    return out;
}
