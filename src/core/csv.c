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
#include "core/units.h"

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
    free(t->is_time);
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

/* Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant, "chrono-Compatible
 * Low-Level Date Algorithms", 2013: days_from_civil). */
static long days_from_civil(long y, int m, int d)
{
    y -= m <= 2;
    long era = (y >= 0 ? y : y - 399) / 400;
    long yoe = y - era * 400;
    long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}

/* `h:mm:ss[.s]` as seconds, and with two parts `mm:ss[.s]` (an elapsed-time
 * logger) or, when hm, `hh:mm` (the time of an ISO 8601 date-time). Parts after
 * the first are below 60; only the last may have a fraction. *end: after it. */
static int parse_clock(const char *s, int hm, double *v, const char **end)
{
    double part[3];
    int n = 0;
    const char *p = s;
    for (;;) {
        if (!isdigit((unsigned char)*p) || n == 3)
            return 0;
        char *e = NULL;
        part[n] = strtod(p, &e);
        if (n > 0 && !(part[n] < 60.0))
            return 0;
        n++;
        p = e;
        if (*p != ':')
            break;
        p++;
    }
    for (int i = 0; i + 1 < n; i++)
        if (part[i] != floor(part[i]))
            return 0;
    if (n < 2)
        return 0;
    *v = n == 3 ? part[0] * 3600.0 + part[1] * 60.0 + part[2]
                : hm ? part[0] * 3600.0 + part[1] * 60.0 : part[0] * 60.0 + part[1];
    *end = p;
    return 1;
}

static int digits(const char *p, int n, int *v)
{
    *v = 0;
    for (int i = 0; i < n; i++) {
        if (!isdigit((unsigned char)p[i]))
            return 0;
        *v = *v * 10 + (p[i] - '0');
    }
    return 1;
}

/* An ISO 8601 date or date-time (ISO 8601-1:2019, 5.4): `YYYY-MM-DD` (or with '/'),
 * then optionally 'T' or ' ' and a time, then 'Z' or an offset +-hh[:mm]; as
 * seconds since 1970-01-01 UTC (a time without an offset is taken as UTC). */
static int parse_datetime(const char *s, double *v)
{
    int y, mo, d;
    if (!digits(s, 4, &y) || (s[4] != '-' && s[4] != '/') || !digits(s + 5, 2, &mo) ||
        s[7] != s[4] || !digits(s + 8, 2, &d) || mo < 1 || mo > 12 || d < 1 || d > 31)
        return 0;
    double t = 0.0;
    const char *p = s + 10;
    if (*p == 'T' || *p == ' ') {
        if (!parse_clock(p + 1, 1, &t, &p) || !(t < 86400.0 + 1.0))
            return 0;
        int oh = 0, om = 0;
        if (*p == 'Z')
            p++;
        else if (*p == '+' || *p == '-') {
            int sign = *p == '-' ? -1 : 1;
            if (!digits(p + 1, 2, &oh))
                return 0;
            p += 3;
            if (*p == ':')
                p++;
            if (digits(p, 2, &om))
                p += 2;
            t -= sign * (oh * 3600.0 + om * 60.0);
        }
    }
    if (*p != '\0')
        return 0;
    *v = (double)days_from_civil(y, mo, d) * 86400.0 + t;
    return 1;
}

/* A lenient timestamp value (csv.h): a date-time, or an elapsed/clock time. */
static int parse_timestamp(const char *s, double *v)
{
    const char *end = NULL;
    if (parse_datetime(s, v))
        return 1;
    return parse_clock(s, 0, v, &end) && *end == '\0';
}

/* One data row of nf fields, each a finite number (underflow to a tiny value is
 * accepted), appended with its line number. Lenient: a timestamp is a value too
 * (seconds), and its column is marked. */
static vc_status csv_row(vc_csv *c, char **fields, int nf, int lenient, int *rows_cap,
                         const char *name, int lineno, vc_error *err)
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
        if ((end == fields[i] || *end != '\0') && lenient && parse_timestamp(fields[i], &v)) {
            if (!c->is_time && !(c->is_time = calloc((size_t)c->n_cols, sizeof *c->is_time)))
                return vc_error_set(err, VC_ERR_NOMEM, name, lineno, "out of memory");
            c->is_time[i] = 1;
            end = fields[i] + strlen(fields[i]);
        }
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

/* A lenient value: a number (a decimal comma when sep is not ','; NaN counts, the
 * reader refuses it with its line) or a timestamp. Scratch copy in buf. */
static int is_value(const char *f, char sep, char *buf, size_t size)
{
    size_t n = strlen(f);
    if (n == 0 || n >= size)
        return 0;
    memcpy(buf, f, n + 1);
    if (sep != ',')
        for (char *p = buf; *p; p++)
            if (*p == ',')
                *p = '.';
    char *end = NULL;
    double v = strtod(buf, &end);
    if (end != buf && *end == '\0')
        return 1;
    return parse_timestamp(buf, &v);
}

/* A units-row field: empty, in brackets, a unit symbol, or a time format (hh:mm:ss). */
static int is_unit_field(const char *f)
{
    size_t n = strlen(f);
    if (n == 0 || (n >= 2 && ((f[0] == '(' && f[n - 1] == ')') || (f[0] == '[' && f[n - 1] == ']'))))
        return 1;
    vc_dim d;
    double sc, off;
    return vc_units_lookup(f, &d, &sc, &off) || strstr(f, "hh") || strstr(f, "HH") ||
           strstr(f, "ss") || strstr(f, "yyyy") || strstr(f, "YYYY");
}

/* One non-comment line of the pre-scan: its number, field count, separator, whether
 * every field is a value (a data row) and whether it reads as a units row. */
typedef struct {
    int line, nf, data, units, text; /* text: no field is a value */
    char sep;
} scan_line;

static scan_line scan_one(char *line, int lineno, char sep_opt)
{
    char *fields[MAX_COLS + 1];
    int quoted[MAX_COLS + 1];
    char buf[128];
    scan_line s = {lineno, 0, 1, 1, 1, sep_opt ? sep_opt : detect_sep(line)};
    s.nf = split_lenient(line, s.sep, fields, quoted, MAX_COLS);
    int text = 0;
    for (int i = 0; i < s.nf && i < MAX_COLS; i++) {
        int value = is_value(fields[i], s.sep, buf, sizeof buf);
        s.data &= value;
        s.units &= !value && is_unit_field(fields[i]);
        s.text &= !value;
        text |= fields[i][0] != '\0';
    }
    s.data &= s.nf >= 2 && s.nf <= MAX_COLS;
    s.units &= text;
    return s;
}

/* The header line of a lenient record with a metadata block before it: the line
 * above the first two data rows of one width, or above its units row when the line
 * above that has the data's width; a header has no number in it. 0 when there are
 * no two such rows or the line above them has a number (a bad row: the first
 * non-comment line is then the header, and the reader says what is wrong). */
static int find_header(const char *text, char sep_opt)
{
    char *buf = strdup(text);
    if (!buf)
        return 0;
    scan_line h[4] = {{0}}; /* h[0] the current line, h[1..3] the ones before */
    int seen = 0, lineno = 0, header = 0;
    for (char *save = buf; save && !header;) {
        char *line = save, *nl = strchr(line, '\n');
        save = nl ? nl + 1 : NULL;
        if (nl)
            *nl = '\0';
        lineno++;
        if (lineno == 1 && (unsigned char)line[0] == 0xEF && (unsigned char)line[1] == 0xBB &&
            (unsigned char)line[2] == 0xBF)
            line += 3;
        if (is_blank_or_comment(line, 1))
            continue;
        memmove(h + 1, h, 3 * sizeof h[0]);
        h[0] = scan_one(line, lineno, sep_opt);
        seen++;
        if (seen < 2 || !h[0].data || !h[1].data || h[0].nf != h[1].nf || h[0].sep != h[1].sep)
            continue;
        if (seen < 3) {
            header = -1; /* data from the first line: no header */
            break;
        }
        header = h[2].text ? h[2].line : -1;
        if (seen >= 4 && h[2].units && h[2].nf <= h[1].nf && h[3].text && h[3].nf == h[1].nf)
            header = h[3].line;
    }
    free(buf);
    return header > 0 ? header : 0;
}

/* Line by line: blank and comment lines skipped, the first other line the header
 * (lenient: the metadata lines before the header found or given are skipped). */
static vc_status csv_lines(vc_csv *c, char *buf, const vc_csv_opts *o, const char *name,
                           vc_error *err)
{
    int lineno = 0, rows_cap = 0;
    int lenient = o && o->lenient;
    int header_at = 0, last_empty = 0;
    if (lenient && o->header_row < 0)
        return vc_error_set(err, VC_ERR_INPUT, name, 0, "header row %d (expected a line number)",
                            o->header_row);
    if (lenient)
        header_at = o->header_row > 0 ? o->header_row : find_header(buf, o->sep);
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
        last_empty = line[0] == '\0';
        if (!c->names && lineno < header_at) {
            c->n_meta += !is_blank_or_comment(line, lenient);
            continue;
        }
        if (!c->names && lineno == header_at && is_blank_or_comment(line, lenient))
            return vc_error_set(err, VC_ERR_INPUT, name, lineno,
                                "header row %d is blank or a comment", header_at);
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
            st = csv_row(c, fields, nf, lenient, &rows_cap, name, lineno, err);
        if (st != VC_OK)
            return st;
    }
    if (!c->names && header_at > 0)
        return vc_error_set(err, VC_ERR_INPUT, name, 0, "header row %d: the file has %d lines",
                            header_at, lineno - last_empty);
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

/* Latin-1 (ISO 8859-1) to UTF-8: each byte >= 0x80 is the code point of the same value,
 * two bytes in UTF-8 (RFC 3629); NULL when out of memory. */
static char *latin1_to_utf8(const char *s, size_t len, size_t *out_len)
{
    char *u = malloc(2 * len + 1);
    if (!u)
        return NULL;
    size_t k = 0;
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x80) {
            u[k++] = (char)c;
        } else {
            u[k++] = (char)(0xc0 | (c >> 6));
            u[k++] = (char)(0x80 | (c & 0x3f));
        }
    }
    u[k] = '\0';
    *out_len = k;
    return u;
}

/* The one text reader's checks (core/fileio.h vc_file_read_text: a regular file, at most
 * VC_TEXT_MAX bytes, no NUL, valid UTF-8, no control characters), with one allowance for
 * bench exports: a file that is not UTF-8 is read as Latin-1 (*latin1 = 1) and then
 * checked as text like any other. */
static vc_status read_csv_text(const char *path, char **text, size_t *len, int *latin1,
                               vc_error *err)
{
    *latin1 = 0;
    vc_status st = vc_file_read_all(path, text, len, err);
    if (st != VC_OK)
        return st;
    if (strlen(*text) != *len)
        st = vc_error_set(err, VC_ERR_INPUT, path, 0, "binary data (NUL byte) in a CSV file");
    else if (*len > VC_TEXT_MAX)
        st = vc_error_set(err, VC_ERR_INPUT, path, 0, "the CSV file is larger than %d MiB",
                          VC_TEXT_MAX >> 20);
    vc_error e1;
    vc_error_clear(&e1);
    if (st == VC_OK && vc_text_check(*text, *len, path, "CSV file", &e1) != VC_OK) {
        size_t n = 0;
        char *u = latin1_to_utf8(*text, *len, &n);
        if (!u) {
            st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        } else {
            free(*text);
            *text = u;
            *len = n;
            *latin1 = 1;
            st = vc_text_check(u, n, path, "CSV file", err); /* control characters */
        }
    }
    if (st != VC_OK) {
        free(*text);
        *text = NULL;
    }
    return st;
}

vc_status vc_csv_read_opts(const char *path, const vc_csv_opts *o, vc_csv **out, vc_error *err)
{
    char *text = NULL;
    size_t len = 0;
    int latin1 = 0;
    *out = NULL;
    vc_status st = read_csv_text(path, &text, &len, &latin1, err);
    if (st != VC_OK)
        return st;
    st = vc_csv_parse_opts(text, path, o, out, err);
    free(text);
    if (st == VC_OK)
        (*out)->latin1 = latin1;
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
