/* csv.h - numeric CSV tables with unit-carrying headers (`t_s,x_m,F_N`).
 *
 * Format: `#` lines are comments (anywhere); the first non-comment line is the
 * header (column names, unique, non-empty); every following non-blank line is a
 * row of exactly that many finite numbers. Readers reject, with file and line:
 * empty files, missing header or rows, wrong field counts, non-numbers, NaN/Inf,
 * duplicate column names. Column checks (required names, increasing time) are
 * separate calls so each caller states what it needs.
 *
 * Bench records (vcoil fit) are read leniently, as instruments write them, only
 * when the caller asks (vc_csv_opts.lenient; docs/fit.md, "Bench files"): a UTF-8
 * BOM; `#`, `%` and `//` comments; `,`, `;` or tab separators (detected from the
 * header or given); double-quoted fields; any non-empty column name ("Current
 * (mA)"); decimal commas when the separator is not a comma; one units row under
 * the header (a row with no number in it, kept in vc_csv.units); trailing empty
 * fields; a metadata block before the header (instrument, serial, settings: the
 * header is the line just above the first two data rows, or above its units row,
 * or the line vc_csv_opts.header_row names); timestamps as values (ISO 8601
 * date-times `2026-12-01T10:00:00.125Z`, `2026-12-01 10:00:00`, dates, and elapsed
 * or clock times `hh:mm:ss.s`, `mm:ss.s`), read as seconds (date-times since
 * 1970-01-01 UTC) with the column marked in vc_csv.is_time. Everything else stays
 * as strict. */
#ifndef VC_CORE_CSV_H
#define VC_CORE_CSV_H

#include "core/error.h"

typedef struct {
    char path[256];      /* name used in messages */
    int n_cols;
    int n_rows;
    char **names;        /* n_cols column names */
    double *data;        /* n_rows * n_cols, row-major */
    int *line;           /* source line number of each row (1-based) */
    int header_line;
    char **units;        /* lenient: n_cols units from the units row (NULL: none) */
    int units_line;      /* its line, 0: none */
    char sep;            /* the separator used */
    int n_meta;          /* lenient: non-comment lines skipped before the header */
    int *is_time;        /* lenient: n_cols flags, 1 where a value was a timestamp
                          * (NULL: none was) */
    int latin1;          /* 1: the file was not UTF-8 and was read as Latin-1 (ISO 8859-1,
                          * what instrument software on Windows often writes: "°C" as the
                          * one byte 0xB0); vc_csv_read says so in no message, the caller does */
} vc_csv;

/* How to read. Zero-initialised: the strict contract above. */
typedef struct {
    int lenient;         /* 1: bench records as instruments write them */
    char sep;            /* lenient: ',', ';' or '\t'; 0: detected from the header */
    int header_row;      /* lenient: the header's line (1-based); lines before it are
                          * skipped. 0: found after any metadata block */
} vc_csv_opts;

/* Read and validate a file. *out is owned by the caller (vc_csv_free). */
vc_status vc_csv_read(const char *path, vc_csv **out, vc_error *err);
/* Same from text in memory; `name` is used in messages. */
vc_status vc_csv_parse(const char *text, const char *name, vc_csv **out, vc_error *err);
/* Either, with options (NULL: strict). */
vc_status vc_csv_read_opts(const char *path, const vc_csv_opts *o, vc_csv **out, vc_error *err);
vc_status vc_csv_parse_opts(const char *text, const char *name, const vc_csv_opts *o,
                            vc_csv **out, vc_error *err);
void vc_csv_free(vc_csv **c);

/* Column index by exact name, or -1. */
int vc_csv_col(const vc_csv *c, const char *name);
/* Indices of the required columns (order free in the file); VC_ERR_INPUT naming
 * the first missing column and the header line otherwise. */
vc_status vc_csv_require(const vc_csv *c, const char *const *names, int n, int *idx,
                         vc_error *err);
/* VC_ERR_INPUT unless column `col` strictly increases (names the offending line). */
vc_status vc_csv_check_increasing(const vc_csv *c, int col, vc_error *err);
/* VC_ERR_INPUT when there are fewer than n rows. */
vc_status vc_csv_check_rows(const vc_csv *c, int n, vc_error *err);

static inline double vc_csv_at(const vc_csv *c, int row, int col)
{
    return c->data[(long)row * c->n_cols + col];
}

/* Copy one column into a malloc'd array (caller frees); NULL on allocation failure. */
double *vc_csv_column(const vc_csv *c, int col);

/* Write atomically with `%.17g` numbers. comment (may be NULL) becomes `#` lines,
 * one per '\n'-separated line. data is row-major n_rows * n_cols. */
vc_status vc_csv_write(const char *path, const char *comment, const char *const *names,
                       int n_cols, const double *data, int n_rows, vc_error *err);

#endif
