/* study_out.c - a study's files (docs/study.md): the point table (study.csv, %.17g so
 * that reading it back gives the same doubles), the summary computed from that table
 * alone (study.json: mean, SD, percentiles, pass fraction, force errors, standardised
 * regression coefficients), the plots, and the merge of shard folders, which builds
 * the same table and so the same bytes. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "plot/plot.h"
#include "study/study_int.h"
#include "core/fileio.h"
#include "core/json.h"

static const char *const OUTS[] = {
#define X(n) #n,
    VC_STUDY_OUTPUTS(X)
#undef X
};
enum { N_OUTS = sizeof OUTS / sizeof OUTS[0] };

static int col_of(const vc_study_result *r, const char *name)
{
    for (int k = 0; k < r->n_cols; k++)
        if (strcmp(r->names[k], name) == 0)
            return k;
    return -1;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Percentile by linear interpolation between order statistics (Hyndman and Fan's
 * type 7, R's default) of the sorted s[0..n-1]. */
static double pct(const double *s, int n, double p)
{
    double h = (n - 1) * p;
    int lo = (int)floor(h);
    if (lo >= n - 1)
        return s[n - 1];
    return s[lo] + (h - lo) * (s[lo + 1] - s[lo]);
}

/* Returns 0 when out of memory (the summary is then not written: never a silent gap). */
static int stats(const vc_study_result *r, int col, cJSON *obj)
{
    int n = r->n_rows;
    double *s = malloc((size_t)(n > 0 ? n : 1) * sizeof *s);
    if (!s)
        return 0;
    double sum = 0;
    int m = 0;
    for (int i = 0; i < n; i++) {
        double v = r->rows[(size_t)i * (size_t)r->n_cols + (size_t)col];
        if (isfinite(v)) {
            s[m++] = v;
            sum += v;
        }
    }
    cJSON *j = cJSON_AddObjectToObject(obj, r->names[col]);
    if (m > 0) {
        double mean = sum / m, ss = 0;
        for (int i = 0; i < m; i++)
            ss += (s[i] - mean) * (s[i] - mean);
        qsort(s, (size_t)m, sizeof *s, cmp_dbl);
        vc_json_num(j, "mean", mean);
        vc_json_num(j, "sd", m > 1 ? sqrt(ss / (m - 1)) : 0);
        vc_json_num(j, "min", s[0]);
        vc_json_num(j, "p05", pct(s, m, 0.05));
        vc_json_num(j, "p50", pct(s, m, 0.50));
        vc_json_num(j, "p95", pct(s, m, 0.95));
        vc_json_num(j, "max", s[m - 1]);
    }
    cJSON_AddNumberToObject(j, "n", m);
    free(s);
    return 1;
}

/* Standardised regression coefficients (Saltelli et al., "Global Sensitivity
 * Analysis: The Primer", 2008, sec. 1.2.5): the least-squares fit of the
 * standardised output on the standardised inputs; for a model close to linear
 * (R^2 near 1) SRC_j^2 is the share of the output's variance due to input j. The
 * normal equations (the inputs' correlation matrix, at most 16 x 16) by Gaussian
 * elimination with partial pivoting; an input that does not vary gets 0. */
static void src(const vc_study_result *r, int ycol, double *b, double *r2)
{
    int k = r->n_vars, n = r->n_rows, nc = r->n_cols;
    double mu[VC_STUDY_MAX_VARS + 1], sd[VC_STUDY_MAX_VARS + 1];
    int cols[VC_STUDY_MAX_VARS + 1];
    for (int j = 0; j < k; j++)
        cols[j] = 1 + j;
    cols[k] = ycol;
    for (int j = 0; j <= k; j++) {
        double s = 0, ss = 0;
        for (int i = 0; i < n; i++)
            s += r->rows[(size_t)i * nc + cols[j]];
        mu[j] = s / n;
        for (int i = 0; i < n; i++) {
            double d = r->rows[(size_t)i * nc + cols[j]] - mu[j];
            ss += d * d;
        }
        sd[j] = n > 1 ? sqrt(ss / (n - 1)) : 0;
    }
    double M[VC_STUDY_MAX_VARS][VC_STUDY_MAX_VARS + 1], ry[VC_STUDY_MAX_VARS];
    for (int a = 0; a < k; a++) {
        for (int c = 0; c <= k; c++) {
            double s = 0;
            if (sd[a] > 0 && sd[c] > 0)
                for (int i = 0; i < n; i++)
                    s += (r->rows[(size_t)i * nc + cols[a]] - mu[a]) * (r->rows[(size_t)i * nc + cols[c]] - mu[c]);
            M[a][c] = sd[a] > 0 && sd[c] > 0 ? s / ((n - 1) * sd[a] * sd[c]) : (a == c ? 1.0 : 0.0);
        }
        ry[a] = M[a][k];
    }
    for (int p = 0; p < k; p++) { /* elimination */
        int piv = p;
        for (int a = p + 1; a < k; a++)
            if (fabs(M[a][p]) > fabs(M[piv][p]))
                piv = a;
        for (int c = 0; c <= k; c++) {
            double t = M[p][c];
            M[p][c] = M[piv][c];
            M[piv][c] = t;
        }
        if (fabs(M[p][p]) < 1e-300)
            continue;
        for (int a = p + 1; a < k; a++) {
            double f = M[a][p] / M[p][p];
            for (int c = p; c <= k; c++)
                M[a][c] -= f * M[p][c];
        }
    }
    for (int p = k - 1; p >= 0; p--) {
        double s = M[p][k];
        for (int c = p + 1; c < k; c++)
            s -= M[p][c] * b[c];
        b[p] = fabs(M[p][p]) < 1e-300 ? 0 : s / M[p][p];
    }
    *r2 = 0;
    for (int j = 0; j < k; j++)
        *r2 += b[j] * ry[j];
    if (!(sd[k] > 0)) {
        for (int j = 0; j < k; j++)
            b[j] = 0;
        *r2 = 0;
    }
}

static void rank_order(const double *b, int k, int *ord)
{
    for (int j = 0; j < k; j++)
        ord[j] = j;
    for (int a = 1; a < k; a++) /* insertion sort by |b| descending, stable */
        for (int c = a; c > 0 && fabs(b[ord[c]]) > fabs(b[ord[c - 1]]); c--) {
            int t = ord[c];
            ord[c] = ord[c - 1];
            ord[c - 1] = t;
        }
}

enum { N_BOOT = 200 };

/* 95 % bootstrap percentile intervals of the SRCs (Efron and Tibshirani, "An
 * Introduction to the Bootstrap", 1993, ch. 13): the rows resampled with replacement
 * N_BOOT times from a fixed stream of the counter generator, so the intervals are a
 * function of the table alone (merged shards give the same bytes). Returns 1, 0 for
 * one row (no intervals then), -1 when out of memory. */
static int src_ci(const vc_study_result *r, int ycol, double *lo, double *hi)
{
    int k = r->n_vars, n = r->n_rows;
    size_t nc = (size_t)r->n_cols;
    if (n <= 1)
        return 0;
    vc_study_result b = *r;
    b.rows = malloc((size_t)n * nc * sizeof *b.rows);
    double *bs = malloc((size_t)N_BOOT * (size_t)k * sizeof *bs);
    int ok = b.rows && bs;
    for (int t = 0; ok && t < N_BOOT; t++) {
        for (int i = 0; i < n; i++) {
            uint64_t at = (uint64_t)t * (uint64_t)n + (uint64_t)i;
            int s = (int)(vc_study_u01(0x5eedULL, at, (uint64_t)ycol) * n);
            s = s < n ? s : n - 1;
            memcpy(b.rows + (size_t)i * nc, r->rows + (size_t)s * nc, nc * sizeof *b.rows);
        }
        double c[VC_STUDY_MAX_VARS], r2;
        src(&b, ycol, c, &r2);
        for (int j = 0; j < k; j++)
            bs[(size_t)j * N_BOOT + (size_t)t] = c[j];
    }
    for (int j = 0; ok && j < k; j++) {
        double *v = bs + (size_t)j * N_BOOT;
        qsort(v, N_BOOT, sizeof *v, cmp_dbl);
        lo[j] = pct(v, N_BOOT, 0.025);
        hi[j] = pct(v, N_BOOT, 0.975);
    }
    free(b.rows);
    free(bs);
    return ok ? 1 : -1;
}

/* Returns 0 when out of memory. */
static int sensitivity(const vc_study_result *r, const char *name, cJSON *obj)
{
    int col = col_of(r, name), k = r->n_vars;
    double b[VC_STUDY_MAX_VARS], r2, lo[VC_STUDY_MAX_VARS], hi[VC_STUDY_MAX_VARS];
    int ord[VC_STUDY_MAX_VARS];
    src(r, col, b, &r2);
    int ci = src_ci(r, col, lo, hi);
    if (ci < 0)
        return 0;
    rank_order(b, k, ord);
    cJSON *j = cJSON_AddObjectToObject(obj, name);
    vc_json_num(j, "r2", r2);
    cJSON *a = cJSON_AddArrayToObject(j, "ranking");
    for (int q = 0; q < k; q++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "key", r->names[1 + ord[q]]);
        vc_json_num(e, "src", b[ord[q]]);
        if (ci) {
            vc_json_num(e, "src_lo", lo[ord[q]]);
            vc_json_num(e, "src_hi", hi[ord[q]]);
        }
        cJSON_AddItemToArray(a, e);
    }
    return 1;
}

static void force_error(const vc_study_result *r, const char *name, const char *label, cJSON *obj)
{
    int col = col_of(r, name);
    double ss = 0, mx = 0;
    int m = 0;
    for (int i = 0; i < r->n_rows; i++) {
        double v = r->rows[(size_t)i * (size_t)r->n_cols + (size_t)col];
        if (isfinite(v)) {
            ss += v * v;
            mx = fmax(mx, fabs(v));
            m++;
        }
    }
    cJSON *j = cJSON_AddObjectToObject(obj, label);
    vc_json_num(j, "rms", m ? sqrt(ss / m) : (double)NAN);
    vc_json_num(j, "max_abs", mx);
}

static cJSON *summary(const vc_study_result *r)
{
    cJSON *root = cJSON_CreateObject();
    int ok = root != NULL;
    cJSON_AddStringToObject(root, "study", r->meta);
    cJSON_AddNumberToObject(root, "points", r->n_points);
    cJSON *vars = cJSON_AddArrayToObject(root, "variables");
    for (int j = 0; j < r->n_vars; j++)
        cJSON_AddItemToArray(vars, cJSON_CreateString(r->names[1 + j]));
    cJSON *outs = cJSON_AddObjectToObject(root, "outputs");
    for (int k = 1 + r->n_vars; k < r->n_cols; k++)
        if (strcmp(r->names[k], "pass") != 0 && strcmp(r->names[k], "mesh_reused") != 0 &&
            strcmp(r->names[k], "worst_check") != 0)
            ok &= stats(r, k, outs);
    /* how often each check is the one closest to its limit */
    static const char *const CHECK[] = {"voltage_peak", "current_peak", "j_peak", "j_rms",
                                        "temperature_rise", "force_rms_error", "force_peak_error",
                                        "latency"};
    int cw = col_of(r, "worst_check"), nw[8] = {0};
    for (int i = 0; i < r->n_rows; i++) {
        double w = r->rows[(size_t)i * (size_t)r->n_cols + (size_t)cw]; /* a merged table's */
        if (w >= 0 && w < 8)
            nw[(int)w]++;
    }
    cJSON *wc = cJSON_AddObjectToObject(root, "worst_check_points");
    for (int k = 0; k < 8; k++)
        if (nw[k])
            cJSON_AddNumberToObject(wc, CHECK[k], nw[k]);
    int cp = col_of(r, "pass"), npass = 0;
    for (int i = 0; i < r->n_rows; i++)
        npass += r->rows[(size_t)i * (size_t)r->n_cols + (size_t)cp] != 0;
    vc_json_num(root, "pass_fraction", r->n_rows ? (double)npass / r->n_rows : (double)NAN);
    cJSON *fe = cJSON_AddObjectToObject(root, "force_error");
    force_error(r, "force_err_nominal", "nominal_kf", fe);
    force_error(r, "force_err_calibrated", "per_key_fit_kf", fe);
    cJSON *se = cJSON_AddObjectToObject(root, "sensitivity");
    ok &= sensitivity(r, "Kf_N_per_A", se);
    ok &= sensitivity(r, "margin", se);
    if (!ok) {
        cJSON_Delete(root);
        return NULL;
    }
    return root;
}

/* Both files through the one atomic writer (core/fileio.h): a unique temporary
 * beside the target, fsync, rename; never over a file the command read. */
static vc_status write_csv(const char *path, const vc_study_result *r, vc_error *err)
{
    vc_afile f;
    vc_status st = vc_afile_open(&f, path, NULL, 0, err);
    if (st != VC_OK)
        return st;
    fprintf(f.fp, "# %s\n", r->meta);
    for (int k = 0; k < r->n_cols; k++)
        fprintf(f.fp, "%s%s", k ? "," : "", r->names[k]);
    fputc('\n', f.fp);
    for (int i = 0; i < r->n_rows; i++)
        for (int k = 0; k < r->n_cols; k++)
            fprintf(f.fp, "%.17g%c", r->rows[(size_t)i * (size_t)r->n_cols + (size_t)k],
                    k + 1 < r->n_cols ? ',' : '\n');
    return vc_afile_commit(&f, err);
}

static vc_status write_text(const char *path, const char *text, vc_error *err)
{
    vc_afile f;
    vc_status st = vc_afile_open(&f, path, NULL, 0, err);
    if (st != VC_OK)
        return st;
    fputs(text, f.fp);
    fputc('\n', f.fp);
    return vc_afile_commit(&f, err);
}

static vc_status plots(const char *out, const vc_study_result *r, vc_error *err)
{
    enum { NB = 20 };
    int col = col_of(r, "Kf_N_per_A"), n = r->n_rows;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < n; i++) {
        double v = r->rows[(size_t)i * (size_t)r->n_cols + (size_t)col];
        if (isfinite(v)) {
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
    }
    if (!(lo <= hi))
        lo = hi = 0;
    if (!(hi > lo)) {
        lo -= 0.5;
        hi += 0.5;
    }
    double cnt[NB] = {0}, hx[2 * NB + 2], hy[2 * NB + 2];
    for (int i = 0; i < n; i++) {
        double u = (r->rows[(size_t)i * (size_t)r->n_cols + (size_t)col] - lo) / (hi - lo) * NB;
        if (isfinite(u)) /* bounded before the cast */
            cnt[u < 1 ? 0 : u >= NB ? NB - 1 : (int)u]++;
    }
    /* a step outline: each bin's top from its left to its right edge */
    hx[0] = lo;
    hy[0] = 0;
    for (int b = 0; b < NB; b++) {
        hx[1 + 2 * b] = lo + (hi - lo) * b / NB;
        hx[2 + 2 * b] = lo + (hi - lo) * (b + 1) / NB;
        hy[1 + 2 * b] = hy[2 + 2 * b] = cnt[b];
    }
    hx[2 * NB + 1] = hi;
    hy[2 * NB + 1] = 0;
    char path[1300];
    snprintf(path, sizeof path, "%s/study_hist.png", out);
    vc_series sh = {"points per bin", hx, hy, 2 * NB + 2, VC_LINE_SOLID, 3};
    vc_panel ph = {"points", &sh, 1, 0};
    vc_figure fh = {"Kf over the study's points", "Kf (N/A)", 900, 500, 0};
    vc_status st = vc_plot_panels(path, &fh, &ph, 1, err);
    if (st != VC_OK)
        return st;
    /* tornado: one bar per input, |SRC| of Kf, the largest on top */
    int k = r->n_vars;
    double b[VC_STUDY_MAX_VARS], r2;
    int ord[VC_STUDY_MAX_VARS];
    src(r, col, b, &r2);
    rank_order(b, k, ord);
    double bv[VC_STUDY_MAX_VARS];
    const char *lab[VC_STUDY_MAX_VARS];
    for (int q = 0; q < k; q++) {
        bv[q] = b[ord[q]];
        lab[q] = r->names[1 + ord[q]];
    }
    snprintf(path, sizeof path, "%s/study_tornado.png", out);
    /* filled bars with their values (2-pixel lines were hard to read) */
    vc_figure ft = {"Sensitivity of Kf: standardised regression coefficients",
                    "SRC (change of Kf in SDs per SD of the input)", 900, 0, 0};
    return vc_plot_bars(path, &ft, lab, bv, k, err);
}

vc_status vc_study_write(const char *out, vc_study_result *r, vc_error *err)
{
    if (mkdir(out, 0777) != 0 && errno != EEXIST)
        return vc_error_set(err, VC_ERR_IO, out, 0, "cannot create the folder: %s", strerror(errno));
    char path[1300];
    snprintf(path, sizeof path, "%s/study.csv", out);
    vc_status st = write_csv(path, r, err);
    if (st != VC_OK || !r->complete)
        return st;
    cJSON_Delete(r->summary);
    r->summary = summary(r);
    char *txt = r->summary ? cJSON_Print(r->summary) : NULL;
    if (!txt)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (study.json)");
    snprintf(path, sizeof path, "%s/study.json", out);
    st = write_text(path, txt, err);
    free(txt);
    return st == VC_OK ? plots(out, r, err) : st;
}

/* ---- merge ---- */

/* A shard's table, read through the hardened reader (core/fileio.h: a regular file,
 * size-capped, recorded as an input so the merge never writes over it). */
static char *read_table(const char *path, vc_error *err)
{
    char *s = NULL;
    size_t n = 0;
    if (vc_file_read_all(path, &s, &n, err) != VC_OK)
        return NULL;
    if (strlen(s) != n) {
        vc_error_set(err, VC_ERR_INPUT, path, 0, "NUL byte in the table (not a vcoil study table)");
        free(s);
        return NULL;
    }
    return s;
}

/* The first shard's header fixes the study's layout: "point", 1..VC_STUDY_MAX_VARS
 * design keys, then exactly the output columns in their order; anything else is not a
 * table this version wrote (and a wrong column count would index past the arrays). */
static vc_status parse_layout(const char *path, const char *hdr, vc_study_result *r, vc_error *err)
{
    int nc = 0;
    const int cap = (int)(sizeof r->names / sizeof r->names[0]);
    for (const char *p = hdr;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (nc == cap || len == 0 || len >= sizeof r->names[0])
            return vc_error_set(err, VC_ERR_INPUT, path, 2, "unexpected columns (not a vcoil study table)");
        memcpy(r->names[nc], p, len);
        r->names[nc++][len] = '\0';
        if (!e)
            break;
        p = e + 1;
    }
    r->n_cols = nc;
    r->n_vars = nc - 1 - N_OUTS;
    if (r->n_vars < 1 || r->n_vars > VC_STUDY_MAX_VARS || strcmp(r->names[0], "point") != 0)
        return vc_error_set(err, VC_ERR_INPUT, path, 2,
                            "unexpected columns: point, 1..%d variables and the %d outputs expected",
                            VC_STUDY_MAX_VARS, N_OUTS);
    for (int j = 1; j <= r->n_vars; j++) {
        char sec[128];
        snprintf(sec, sizeof sec, "%s", r->names[j]);
        char *dot = strchr(sec, '.');
        if (dot)
            *dot = '\0';
        if (!dot || vc_design_find(sec, dot + 1) < 0)
            return vc_error_set(err, VC_ERR_INPUT, path, 2, "column %d '%s' is not a design key", j + 1,
                                r->names[j]);
    }
    for (int k = 0; k < N_OUTS; k++)
        if (strcmp(r->names[1 + r->n_vars + k], OUTS[k]) != 0)
            return vc_error_set(err, VC_ERR_INPUT, path, 2, "column %d is '%s', expected '%s'",
                                2 + r->n_vars + k, r->names[1 + r->n_vars + k], OUTS[k]);
    return VC_OK;
}

/* One row "i,v1,...": every field a number, i a point of the study. */
static vc_status parse_row(const char *path, int ln, char *row, const vc_study_result *r,
                           double *v, int *point, vc_error *err)
{
    char *p = row, *end = row;
    int k = 0;
    for (; k < r->n_cols; k++) {
        v[k] = strtod(p, &end);
        if (end == p)
            break;
        p = *end == ',' ? end + 1 : end;
    }
    if (k != r->n_cols || *end != '\0' || !(v[0] >= 0 && v[0] < r->n_points) || v[0] != floor(v[0]))
        return vc_error_set(err, VC_ERR_INPUT, path, ln, "bad row (%d fields of %d, or a point not "
                            "in 0..%d)", k, r->n_cols, r->n_points - 1);
    *point = (int)v[0];
    return VC_OK;
}

/* The first line "# vcoil study: points=N seed=S [lhs] id=H shard=K/N": the study's
 * identity (the design's hash, the variables and distributions, the options:
 * study.c) without the shard part; every shard must carry the same. */
static vc_status parse_meta(const char *path, const char *line, char *meta, size_t size, int *np,
                            vc_error *err)
{
    if (!line || strncmp(line, "# vcoil study: ", 15) != 0 || strlen(line + 2) >= size)
        return vc_error_set(err, VC_ERR_INPUT, path, 1, "not a vcoil study table");
    snprintf(meta, size, "%s", line + 2);
    char *sh = strstr(meta, " shard=");
    if (sh)
        *sh = '\0';
    const char *pp = strstr(meta, "points=");
    char *end = NULL;
    long n = pp ? strtol(pp + 7, &end, 10) : 0;
    if (!pp || end == pp + 7 || *end != ' ' || n < 1 || n > VC_STUDY_MAX_POINTS)
        return vc_error_set(err, VC_ERR_INPUT, path, 1, "not a vcoil study table (points=)");
    if (!strstr(meta, " id="))
        return vc_error_set(err, VC_ERR_INPUT, path, 1,
                            "a shard without the study's identity (id=; written by an older vcoil?)");
    *np = (int)n;
    return VC_OK;
}

/* Read shard d into r (the first one sets the layout) and mark its points in have. */
static vc_status merge_one(const char *dir, int d, vc_study_result *r, char **have, int *seen,
                           vc_error *err)
{
    char path[1300];
    snprintf(path, sizeof path, "%s/study.csv", dir);
    char *txt = read_table(path, err);
    if (!txt)
        return err->status;
    char *save = NULL, *line = strtok_r(txt, "\n", &save);
    char meta[sizeof r->meta];
    int np = 0;
    vc_status st = parse_meta(path, line, meta, sizeof meta, &np, err);
    char *hdr = st == VC_OK ? strtok_r(NULL, "\n", &save) : NULL;
    if (st == VC_OK && !hdr)
        st = vc_error_set(err, VC_ERR_INPUT, path, 2, "no header line");
    if (st == VC_OK && d == 0) {
        snprintf(r->meta, sizeof r->meta, "%s", meta);
        r->n_points = np;
        if ((st = parse_layout(path, hdr, r, err)) == VC_OK) {
            r->rows = calloc((size_t)np * (size_t)r->n_cols, sizeof *r->rows);
            *have = calloc((size_t)np, 1);
            if (!r->rows || !*have)
                st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        }
    } else if (st == VC_OK) {
        vc_study_result shape;
        if (strcmp(meta, r->meta) != 0)
            st = vc_error_set(err, VC_ERR_INPUT, path, 1, "a shard of another study ('%s', not '%s')",
                              meta, r->meta);
        else if ((st = parse_layout(path, hdr, &shape, err)) == VC_OK) {
            int same = shape.n_cols == r->n_cols;
            for (int k = 0; same && k < r->n_cols; k++)
                same = strcmp(shape.names[k], r->names[k]) == 0;
            if (!same)
                st = vc_error_set(err, VC_ERR_INPUT, path, 2, "a shard of another study (other columns)");
        }
    }
    int ln = 2;
    for (char *row = st == VC_OK ? strtok_r(NULL, "\n", &save) : NULL; st == VC_OK && row;
         row = strtok_r(NULL, "\n", &save)) {
        double v[VC_STUDY_MAX_VARS + 1 + N_OUTS];
        int i = 0;
        if ((st = parse_row(path, ++ln, row, r, v, &i, err)) != VC_OK)
            break;
        if ((*have)[i]) {
            st = vc_error_set(err, VC_ERR_INPUT, path, ln, "point %d appears twice", i);
            break;
        }
        (*have)[i] = 1;
        (*seen)++;
        memcpy(r->rows + (size_t)i * (size_t)r->n_cols, v, (size_t)r->n_cols * sizeof *v);
    }
    free(txt);
    return st;
}

vc_status vc_study_merge(const char *const *dirs, int n_dirs, const char *out,
                             vc_study_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    for (int d = 0; d < n_dirs; d++)
        if (strcmp(out, dirs[d]) == 0 || vc_file_same(out, dirs[d]))
            return vc_error_set(err, VC_ERR_INPUT, out, 0,
                                "the output folder is an input shard (choose another -o)");
    vc_outdir od; /* new, empty (subfolders allowed: the shards) or a study's; locked */
    vc_status st = vc_outdir_begin(&od, out, NULL, err);
    if (st != VC_OK) {
        vc_outdir_free(&od);
        return st;
    }
    char *have = NULL;
    int seen = 0;
    for (int d = 0; st == VC_OK && d < n_dirs; d++)
        st = merge_one(dirs[d], d, r, &have, &seen, err);
    if (st == VC_OK && seen != r->n_points) {
        int miss = 0;
        while (miss < r->n_points && have[miss])
            miss++;
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%d of %d points missing (first: point %d)",
                          r->n_points - seen, r->n_points, miss);
    }
    free(have);
    if (st == VC_OK) {
        r->n_rows = r->n_points;
        r->complete = 1;
        st = vc_study_write(out, r, err);
    }
    vc_error e2;
    vc_error_clear(&e2);
    vc_status se = vc_outdir_end(&od, st == VC_OK, st == VC_OK ? err : &e2);
    vc_outdir_free(&od);
    return st != VC_OK ? st : se;
}
