/* csv.c - numeric CSV reader (strict, or lenient for bench records) and atomic
 * writer (formats in csv.h). */
#include "core/csv.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"

void vc_csv_free(vc_csv **c)
{
    if (!c || !*c)
        return;
    vc_csv *t = *c;
    if (t->names) {
        for (int i = 0; i < t->n_cols; i++)
            free(t->names[i]);
        free(t->names);
    }
    if (t->units) {
        for (int i = 0; i < t->n_cols; i++)
            free(t->units[i]);
        free(t->units);
    }
    free(t->data);
    free(t->line);
    free(t);
    *c = NULL;
}

/* Trim spaces and a trailing '\r' in place; returns the start. */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

static int is_blank_or_comment(const char *s, int lenient)
{
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    if (lenient && (*s == '%' || (s[0] == '/' && s[1] == '/')))
        return 1;
    return *s == '\0' || *s == '#';
}

/* The separator of a lenient header: a tab or a ';' outside quotes wins over ','
 * (spreadsheets in decimal-comma locales write ';', many loggers tabs). */
static char detect_sep(const char *s)
{
    int tab = 0, semi = 0, inq = 0;
    for (; *s; s++) {
        if (*s == '"')
            inq = !inq;
        else if (!inq && *s == '\t')
            tab++;
        else if (!inq && *s == ';')
            semi++;
    }
    return tab ? '\t' : semi ? ';' : ',';
}

/* Lenient split at sep in place, RFC 4180 quoting ("" inside quotes is one quote);
 * fields are trimmed, *quoted[i] says whether field i was quoted. Trailing empty
 * unquoted fields (a separator at the end of each line) are dropped. Returns the
 * field count (cap + 1 when there are more). */
static int split_lenient(char *s, char sep, char **fields, int *quoted, int cap)
{
    int n = 0;
    char *r = s;
    for (;;) {
        while (*r == ' ' || (*r == '\t' && sep != '\t'))
            r++;
        if (n == cap)
            return cap + 1;
        char *w = r, *start = r;
        int q = 0;
        if (*r == '"') {
            q = 1;
            r++;
            while (*r) {
                if (*r == '"' && r[1] == '"') {
                    *w++ = '"';
                    r += 2;
                } else if (*r == '"') {
                    r++;
                    break;
                } else {
                    *w++ = *r++;
                }
            }
            /* text between the closing quote and the separator is ignored */
            while (*r && *r != sep)
                r++;
        } else {
            while (*r && *r != sep)
                *w++ = *r++;
        }
        int more = *r == sep;
        *w = '\0';
        fields[n] = q ? start : trim(start);
        quoted[n++] = q;
        if (!more)
            break;
        r++;
    }
    while (n > 1 && !quoted[n - 1] && fields[n - 1][0] == '\0')
        n--;
    return n;
}

/* Split `s` at commas in place; at most `cap` fields. Returns the field count
 * (cap + 1 when there are more). */
static int split(char *s, char **fields, int cap)
{
    int n = 0;
    for (;;) {
        char *comma = strchr(s, ',');
        if (comma)
            *comma = '\0';
        if (n == cap)
            return cap + 1;
        fields[n++] = trim(s);
        if (!comma)
            break;
        s = comma + 1;
    }
    return n;
}

static int valid_name(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!(isalnum((unsigned char)*s) || *s == '_' || *s == '.' || *s == '-'))
            return 0;
    return 1;
}

enum { MAX_COLS = 64 };

/* The header's nf fields as column names: valid, distinct, at most MAX_COLS. */
static vc_status csv_header(vc_csv *c, char **fields, int nf, int lenient, const char *name,
                            int lineno, vc_error *err)
{
    if (nf > MAX_COLS)
        return vc_error_set(err, VC_ERR_INPUT, name, lineno, "header has more than %d columns",
                            MAX_COLS);
    c->names = calloc((size_t)nf, sizeof *c->names);
    if (!c->names)
        return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
    c->n_cols = nf;
    c->header_line = lineno;
    for (int i = 0; i < nf; i++) {
        if (lenient && fields[i][0] == '\0')
            return vc_error_set(err, VC_ERR_INPUT, name, lineno, "header column %d is empty",
                                i + 1);
        if (!lenient && !valid_name(fields[i]))
            return vc_error_set(err, VC_ERR_INPUT, name, lineno,
                                "header column %d: '%s' is not a column name "
                                "(expected names such as t_s, F_N)",
                                i + 1, fields[i]);
        for (int j = 0; j < i; j++)
            if (strcmp(c->names[j], fields[i]) == 0)
                return vc_error_set(err, VC_ERR_INPUT, name, lineno, "duplicate column '%s'",
                                    fields[i]);
        c->names[i] = strdup(fields[i]);
        if (!c->names[i])
            return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
    }
    return VC_OK;
}

/* Room for one more row: the capacity doubles from 256 rows, up to 2^26. */
static vc_status csv_reserve(vc_csv *c, int *rows_cap, const char *name, int lineno,
                             vc_error *err)
{
    if (c->n_rows < *rows_cap)
        return VC_OK;
    int ncap = *rows_cap ? *rows_cap * 2 : 256;
    if (ncap > (1 << 26))
        return vc_error_set(err, VC_ERR_INPUT, name, lineno, "too many rows");
    double *nd = realloc(c->data, (size_t)ncap * (size_t)c->n_cols * sizeof *nd);
    if (!nd)
        return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
    c->data = nd;
    int *nlines = realloc(c->line, (size_t)ncap * sizeof *nlines);
    if (!nlines)
        return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
    c->line = nlines;
    *rows_cap = ncap;
    return VC_OK;
}

/* One data row of nf fields, each a finite number (underflow to a tiny value is
 * accepted), appended with its line number. */
static vc_status csv_row(vc_csv *c, char **fields, int nf, int *rows_cap, const char *name,
                         int lineno, vc_error *err)
{
    if (nf != c->n_cols)
        return vc_error_set(err, VC_ERR_INPUT, name, lineno, "%d fields, expected %d (%s...)",
                            nf > MAX_COLS ? MAX_COLS + 1 : nf, c->n_cols, c->names[0]);
    /* lenient with ';' or tab: decimal commas (only nf fields exist, checked above) */
    if (c->sep != '\0' && c->sep != ',')
        for (int i = 0; i < nf; i++)
            for (char *p = fields[i]; *p; p++)
                if (*p == ',')
                    *p = '.';
    vc_status st = csv_reserve(c, rows_cap, name, lineno, err);
    if (st != VC_OK)
        return st;
    for (int i = 0; i < nf; i++) {
        char *end = NULL;
        errno = 0;
        double v = strtod(fields[i], &end);
        if (end == fields[i] || *end != '\0')
            return vc_error_set(err, VC_ERR_INPUT, name, lineno,
                                "column '%s': '%s' is not a number", c->names[i], fields[i]);
        if ((!isfinite(v) || errno == ERANGE) && (!isfinite(v) || fabs(v) > 1.0))
            return vc_error_set(err, VC_ERR_INPUT, name, lineno,
                                "column '%s': '%s' is not a finite number", c->names[i],
                                fields[i]);
        c->data[(size_t)c->n_rows * (size_t)c->n_cols + (size_t)i] = v;
    }
    c->line[c->n_rows] = lineno;
    c->n_rows++;
    return VC_OK;
}

/* A lenient units row: no field of it is a number ("mA", "(N)", "[V]", ""), and at
 * least one is not empty. Kept without brackets. */
static int is_units_row(char **fields, int nf)
{
    int text = 0;
    for (int i = 0; i < nf; i++) {
        if (fields[i][0] == '\0')
            continue;
        char *end = NULL;
        strtod(fields[i], &end);
        if (end != fields[i])
            return 0;
        text = 1;
    }
    return text;
}

static vc_status csv_units(vc_csv *c, char **fields, int nf, const char *name, int lineno,
                           vc_error *err)
{
    c->units = calloc((size_t)c->n_cols, sizeof *c->units);
    if (!c->units)
        return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
    c->units_line = lineno;
    for (int i = 0; i < nf && i < c->n_cols; i++) {
        char *u = fields[i];
        size_t n = strlen(u);
        if (n >= 2 && ((u[0] == '(' && u[n - 1] == ')') || (u[0] == '[' && u[n - 1] == ']'))) {
            u[n - 1] = '\0';
            u++;
        }
        u = trim(u);
        if (*u && !(c->units[i] = strdup(u)))
            return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
    }
    return VC_OK;
}

/* Line by line: blank and comment lines skipped, the first other line the header. */
static vc_status csv_lines(vc_csv *c, char *buf, const vc_csv_opts *o, const char *name,
                           vc_error *err)
{
    int lineno = 0, rows_cap = 0;
    int lenient = o && o->lenient;
    char *save = buf;
    char *fields[MAX_COLS + 1];
    int quoted[MAX_COLS + 1];
    /* a UTF-8 byte-order mark, as spreadsheets write it */
    if (lenient && (unsigned char)save[0] == 0xEF && (unsigned char)save[1] == 0xBB &&
        (unsigned char)save[2] == 0xBF)
        save += 3;
    while (save) {
        char *line = save;
        char *nl = strchr(line, '\n');
        if (nl) {
            *nl = '\0';
            save = nl + 1;
        } else {
            save = NULL;
        }
        lineno++;
        if (is_blank_or_comment(line, lenient))
            continue;
        int nf;
        if (lenient) {
            if (!c->names)
                c->sep = o->sep ? o->sep : detect_sep(line);
            nf = split_lenient(line, c->sep, fields, quoted, MAX_COLS);
        } else {
            c->sep = ',';
            nf = split(line, fields, MAX_COLS);
        }
        vc_status st;
        if (!c->names)
            st = csv_header(c, fields, nf, lenient, name, lineno, err);
        else if (lenient && c->n_rows == 0 && !c->units && nf <= c->n_cols &&
                 is_units_row(fields, nf))
            st = csv_units(c, fields, nf, name, lineno, err);
        else
            st = csv_row(c, fields, nf, &rows_cap, name, lineno, err);
        if (st != VC_OK)
            return st;
    }
    if (!c->names)
        return vc_error_set(err, VC_ERR_INPUT, name, 0, "empty file (no header line)");
    if (c->n_rows == 0)
        return vc_error_set(err, VC_ERR_INPUT, name, c->header_line,
                            "no data rows after the header");
    return VC_OK;
}

vc_status vc_csv_parse(const char *text, const char *name, vc_csv **out, vc_error *err)
{
    return vc_csv_parse_opts(text, name, NULL, out, err);
}

vc_status vc_csv_parse_opts(const char *text, const char *name, const vc_csv_opts *o,
                            vc_csv **out, vc_error *err)
{
    *out = NULL;
    vc_status st = VC_OK;
    vc_csv *c = calloc(1, sizeof *c);
    char *buf = strdup(text);
    if (!c || !buf) {
        st = vc_error_set(err, VC_ERR_NOMEM, name, 0, "out of memory");
    } else {
        snprintf(c->path, sizeof c->path, "%s", name);
        st = csv_lines(c, buf, o, name, err);
    }
    free(buf);
    if (st != VC_OK) {
        vc_csv_free(&c);
        return st;
    }
    *out = c;
    return VC_OK;
}

vc_status vc_csv_read(const char *path, vc_csv **out, vc_error *err)
{
    return vc_csv_read_opts(path, NULL, out, err);
}

vc_status vc_csv_read_opts(const char *path, const vc_csv_opts *o, vc_csv **out, vc_error *err)
{
    char *text = NULL;
    size_t len = 0;
    *out = NULL;
    vc_status st = vc_file_read_all(path, &text, &len, err);
    if (st != VC_OK)
        return st;
    if (strlen(text) != len) {
        free(text);
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "binary data (NUL byte) in a CSV file");
    }
    st = vc_csv_parse_opts(text, path, o, out, err);
    free(text);
    return st;
}

int vc_csv_col(const vc_csv *c, const char *name)
{
    for (int i = 0; i < c->n_cols; i++)
        if (strcmp(c->names[i], name) == 0)
            return i;
    return -1;
}

vc_status vc_csv_require(const vc_csv *c, const char *const *names, int n, int *idx,
                         vc_error *err)
{
    for (int k = 0; k < n; k++) {
        idx[k] = vc_csv_col(c, names[k]);
        if (idx[k] < 0) {
            char have[256] = "";
            for (int i = 0; i < c->n_cols; i++) {
                size_t used = strlen(have);
                snprintf(have + used, sizeof have - used, "%s%s", i ? "," : "", c->names[i]);
            }
            return vc_error_set(err, VC_ERR_INPUT, c->path, c->header_line,
                                "missing column '%s' (header has: %s)", names[k], have);
        }
    }
    return VC_OK;
}

vc_status vc_csv_check_increasing(const vc_csv *c, int col, vc_error *err)
{
    for (int r = 1; r < c->n_rows; r++) {
        if (!(vc_csv_at(c, r, col) > vc_csv_at(c, r - 1, col)))
            return vc_error_set(err, VC_ERR_INPUT, c->path, c->line[r],
                                "column '%s' must increase strictly (%.17g after %.17g)",
                                c->names[col], vc_csv_at(c, r, col), vc_csv_at(c, r - 1, col));
    }
    return VC_OK;
}

vc_status vc_csv_check_rows(const vc_csv *c, int n, vc_error *err)
{
    if (c->n_rows < n)
        return vc_error_set(err, VC_ERR_INPUT, c->path, c->header_line,
                            "%d data rows, at least %d needed", c->n_rows, n);
    return VC_OK;
}

double *vc_csv_column(const vc_csv *c, int col)
{
    double *v = malloc((size_t)(c->n_rows > 0 ? c->n_rows : 1) * sizeof *v);
    if (!v)
        return NULL;
    for (int r = 0; r < c->n_rows; r++)
        v[r] = vc_csv_at(c, r, col);
    return v;
}

vc_status vc_csv_write(const char *path, const char *comment, const char *const *names,
                       int n_cols, const double *data, int n_rows, vc_error *err)
{
    vc_afile f;
    vc_status st = vc_afile_open(&f, path, NULL, 0, err);
    if (st != VC_OK)
        return st;
    if (comment) {
        const char *p = comment;
        while (*p) {
            const char *nl = strchr(p, '\n');
            int len = nl ? (int)(nl - p) : (int)strlen(p);
            fprintf(f.fp, "# %.*s\n", len, p);
            p += len;
            if (*p == '\n')
                p++;
        }
    }
    for (int i = 0; i < n_cols; i++)
        fprintf(f.fp, "%s%s", i ? "," : "", names[i]);
    fputc('\n', f.fp);
    for (int r = 0; r < n_rows; r++) {
        for (int i = 0; i < n_cols; i++)
            fprintf(f.fp, "%s%.17g", i ? "," : "", data[(size_t)r * (size_t)n_cols + (size_t)i]);
        fputc('\n', f.fp);
    }
    return vc_afile_commit(&f, err);
}
