/* fit_core.c - the linear least-squares engine with outlier detection, intervals,
 * records from CSV files, results, the dispatcher and the Kf comparison.
 *
 * Method (every linear fit): a bisquare M-estimate (Tukey's biweight, tuning 4.685,
 * iteratively reweighted least squares in gsl_multifit_robust; Holland & Welsch,
 * Commun. Stat. A6 (1977) 813) gives a fit the gross errors do not pull; rows far
 * from it on the robust scale of its residuals are candidates, and a candidate is an
 * outlier only when the fit of the other rows predicts it worse than a Bonferroni t
 * limit (robust_mark below: a record of good points loses one with probability
 * 0.001, whatever its length). Ordinary least squares on the
 * remaining rows (gsl_multifit_linear) then gives the estimate and its classical
 * covariance s^2 (X'X)^-1, s^2 = SSR / (n - p), and the intervals are
 * value +- t_{(1+conf)/2, n-p} se (Student t; e.g. Draper & Smith, Applied Regression
 * Analysis, 3rd ed., 1998, 3.2). Refitting without the rejected rows keeps the exact
 * t intervals of the Gaussian model for the clean data. */
#include "fit/fit_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit.h>

static const char *const KIND_NAMES[VC_FIT_KIND_COUNT_] = {"kf", "r", "l", "dynamic", "kfx",
                                                           "hall"};

const char *vc_fit_kind_str(vc_fit_kind k)
{
    return (int)k >= 0 && k < VC_FIT_KIND_COUNT_ ? KIND_NAMES[k] : "unknown";
}

int vc_fit_kind_parse(const char *name)
{
    for (int k = 0; k < VC_FIT_KIND_COUNT_; k++)
        if (name && strcmp(name, KIND_NAMES[k]) == 0)
            return k;
    return -1;
}

const char *const *vc_fit_columns(vc_fit_kind k)
{
    static const char *const kf[] = {"i_A", "F_N", NULL};
    static const char *const r[] = {"i_A", "V_V", NULL};
    static const char *const l[] = {"t_s", "V_V", "i_A", NULL};
    static const char *const dyn[] = {"t_s", "V_V", "i_A", "x_m", NULL};
    static const char *const kfx[] = {"x_m", "i_A", "F_N", NULL};
    static const char *const hall[] = {"x_m", "U_front_V", "U_rear_V", NULL};
    switch (k) {
    case VC_FIT_KF: return kf;
    case VC_FIT_R: return r;
    case VC_FIT_L: return l;
    case VC_FIT_DYNAMIC: return dyn;
    case VC_FIT_KFX: return kfx;
    case VC_FIT_HALL: return hall;
    case VC_FIT_KIND_COUNT_: break;
    }
    return NULL;
}

void vc_fit_options_default(vc_fit_options *o)
{
    memset(o, 0, sizeof *o);
    o->confidence = 0.95;
    o->robust = 1;
    o->tune = 4.685;
    o->outlier_alpha = 0.001;
    o->max_iter = 200;
    o->alpha_per_K = 0.00393; /* IEC 60028, annealed copper at 20 degC */
    o->t_ref_K = 293.15;
    o->filter_window = 0;
    o->cond_warn = 30.0;
    o->kfx_max_order = 6;
    o->kfx_limit = 0.82;
    o->hall_order = 0;
}

vc_status vc_fit_data_from_csv(vc_fit_kind k, const vc_csv *c, vc_fit_data *d, double **tbuf,
                               vc_error *err)
{
    const char *const *names = vc_fit_columns(k);
    memset(d, 0, sizeof *d);
    if (tbuf)
        *tbuf = NULL;
    if (!names)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "unknown fit kind %d", (int)k);
    int n = 0, idx[4];
    while (names[n])
        n++;
    vc_status s = vc_csv_require(c, names, n, idx, err);
    if (s != VC_OK)
        return s;
    d->file = c->path;
    d->header_line = c->header_line;
    d->n = c->n_rows;
    d->stride = c->n_cols;
    d->line = c->line;
    for (int j = 0; j < n; j++)
        d->col[j] = c->data + idx[j];
    int tc = k == VC_FIT_R ? vc_csv_col(c, "T_degC") : -1;
    if (tc >= 0 && tbuf) {
        double *t = vc_csv_column(c, tc);
        if (!t && c->n_rows > 0)
            return vc_error_set(err, VC_ERR_NOMEM, c->path, 0, "out of memory");
        for (int j = 0; j < c->n_rows; j++) {
            t[j] += 273.15;
            if (!(t[j] > 0.0)) {
                int line = c->line[j];
                free(t);
                return vc_error_set(err, VC_ERR_INPUT, c->path, line,
                                    "T_degC below absolute zero");
            }
        }
        *tbuf = t;
        d->temp = t;
    }
    return VC_OK;
}

double fit_at(const vc_fit_data *d, int k, int j)
{
    return d->col[k][(long)j * (d->stride > 0 ? d->stride : 1)];
}

int fit_line(const vc_fit_data *d, int j)
{
    return d->line ? d->line[j] : d->header_line + 1 + j;
}

void fit_range(const vc_fit_data *d, int k, double *lo, double *hi, double *mean)
{
    double a = HUGE_VAL, b = -HUGE_VAL, s = 0.0;
    for (int j = 0; j < d->n; j++) {
        double v = fit_at(d, k, j);
        a = fmin(a, v);
        b = fmax(b, v);
        s += v;
    }
    if (lo)
        *lo = a;
    if (hi)
        *hi = b;
    if (mean)
        *mean = d->n > 0 ? s / d->n : 0.0;
}

static int cmp_dbl(const void *pa, const void *pb)
{
    double a = *(const double *)pa, b = *(const double *)pb;
    return (a > b) - (a < b);
}

int fit_distinct(const double *v, int n, double *tmp)
{
    if (n <= 0)
        return 0;
    memcpy(tmp, v, sizeof(double) * (size_t)n);
    qsort(tmp, (size_t)n, sizeof(double), cmp_dbl);
    int k = 1;
    for (int j = 1; j < n; j++)
        k += tmp[j] != tmp[j - 1];
    return k;
}

double fit_tq(double confidence, double dof)
{
    if (!(dof >= 1.0))
        return (double)NAN;
    return gsl_cdf_tdist_Pinv(0.5 + 0.5 * confidence, dof);
}

double fit_cond(const double *X, int n, int p)
{
    if (n < p || p < 1)
        return HUGE_VAL;
    gsl_matrix *A = gsl_matrix_alloc((size_t)n, (size_t)p);
    gsl_matrix *V = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_vector *S = gsl_vector_alloc((size_t)p), *w = gsl_vector_alloc((size_t)p);
    double cond = HUGE_VAL;
    if (!A || !V || !S || !w)
        goto cleanup;
    for (int c = 0; c < p; c++) {
        double nn = 0.0;
        for (int j = 0; j < n; j++)
            nn += X[(long)j * p + c] * X[(long)j * p + c];
        nn = nn > 0.0 ? 1.0 / sqrt(nn) : 0.0;
        for (int j = 0; j < n; j++)
            gsl_matrix_set(A, (size_t)j, (size_t)c, X[(long)j * p + c] * nn);
    }
    int rc = gsl_linalg_SV_decomp(A, V, S, w);
    if (rc == GSL_SUCCESS) {
        double smax = gsl_vector_get(S, 0), smin = gsl_vector_get(S, (size_t)p - 1);
        cond = smin > 0.0 ? smax / smin : HUGE_VAL;
    }
cleanup:
    gsl_vector_free(w);
    gsl_vector_free(S);
    gsl_matrix_free(V);
    gsl_matrix_free(A);
    return cond;
}

static int cmp_dbl(const void *pa, const void *pb);

/* Median of v[0..n-1] (reorders v). */
static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_dbl);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The bisquare M-estimate on the used rows into coef (GSL's IRLS). */
static vc_status bisquare(const double *X, const double *y, int n, int p, int m,
                          const vc_fit_options *o, const int *used, double *coef, vc_error *err)
{
    gsl_matrix *A = gsl_matrix_alloc((size_t)m, (size_t)p);
    gsl_vector *b = gsl_vector_alloc((size_t)m), *c = gsl_vector_alloc((size_t)p);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_multifit_robust_workspace *w =
        gsl_multifit_robust_alloc(gsl_multifit_robust_bisquare, (size_t)m, (size_t)p);
    vc_status st = VC_OK;
    if (!A || !b || !c || !cov || !w) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the robust fit");
        goto cleanup;
    }
    for (int j = 0, r = 0; j < n; j++) {
        if (!used[j])
            continue;
        for (int k = 0; k < p; k++)
            gsl_matrix_set(A, (size_t)r, (size_t)k, X[(long)j * p + k]);
        gsl_vector_set(b, (size_t)r, y[j]);
        r++;
    }
    gsl_multifit_robust_tune(o->tune, w);
    gsl_multifit_robust_maxiter((size_t)o->max_iter, w);
    int rc = gsl_multifit_robust(A, b, c, cov, w);
    /* GSL_EMAXITER: the reweighting cycles between two nearly equal solutions (a
     * point sitting at the rejection edge); the last estimate is still a fit that
     * gross outliers do not pull, which is all it is used for here. */
    if (rc != GSL_SUCCESS && rc != GSL_EMAXITER) {
        st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "robust regression failed: %s",
                          gsl_strerror(rc));
        goto cleanup;
    }
    for (int k = 0; k < p; k++)
        coef[k] = gsl_vector_get(c, (size_t)k);
cleanup:
    gsl_multifit_robust_free(w);
    gsl_matrix_free(cov);
    gsl_vector_free(c);
    gsl_vector_free(b);
    gsl_matrix_free(A);
    return st;
}

static vc_status lin_solve(const double *X, const double *y, int n, int p, int m,
                           const int *used, linfit *lf, vc_error *err);

/* Outlier screening (docs/fit.md, "Outliers"). 1: the bisquare M-estimate gives a
 * line the gross errors do not pull; 2: rows whose residual from it exceeds 2.5
 * robust standard deviations (1.4826 MAD, Hampel 1974) are candidates; 3: least
 * squares on the other rows predicts each candidate, and it is rejected only when
 * its prediction residual e exceeds t_{1 - alpha/(2n), m-p} times its standard
 * deviation s sqrt(1 + x (X'X)^-1 x') (the Bonferroni outlier test on the
 * externally studentized residual; Cook & Weisberg, Residuals and Influence in
 * Regression, 1982, 2.2.2): a record of n good Gaussian points loses one with
 * probability about alpha (somewhat more: the candidates' removal trims the scale),
 * whatever n, and a candidate the MAD's small-sample noise made (a 20-point record's
 * MAD is uncertain by about 25 %) stays. The bisquare's own zero weights, used
 * before, rejected good points of small records: 9 of 400 clean 20-point records
 * lost one, 3 of 400 with this test (tests/test_fit.c). */
static vc_status robust_mark(const double *X, const double *y, int n, int p, int m,
                             const vc_fit_options *o, int *used, linfit *lf, vc_error *err)
{
    double coef[FIT_MAXP];
    vc_status st = bisquare(X, y, n, p, m, o, used, coef, err);
    double *r = malloc(sizeof(double) * (size_t)n * 2);
    int *keep = malloc(sizeof(int) * (size_t)n);
    if (st == VC_OK && (!r || !keep))
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the robust fit");
    if (st != VC_OK)
        goto cleanup;
    double *a = r + n;
    int k = 0;
    for (int j = 0; j < n; j++) {
        r[j] = y[j];
        for (int q = 0; q < p; q++)
            r[j] -= X[(long)j * p + q] * coef[q];
        if (used[j])
            a[k++] = r[j];
    }
    double med = median(a, k);
    for (int j = 0, i = 0; j < n; j++)
        if (used[j])
            a[i++] = fabs(r[j] - med);
    double scale = 1.4826 * median(a, k);
    lf->screened = 1;
    lf->scale_robust = scale;
    lf->crit = (double)NAN;
    int kept = 0;
    for (int j = 0; j < n; j++) {
        keep[j] = used[j] && !(fabs(r[j]) > 2.5 * scale);
        kept += keep[j];
    }
    /* no candidate, a perfect fit, or too few rows left to judge them: all stay */
    if (kept == m || !(scale > 0.0) || kept < p + 2)
        goto cleanup;
    linfit clean;
    memset(&clean, 0, sizeof clean);
    if ((st = lin_solve(X, y, n, p, kept, keep, &clean, err)) != VC_OK)
        goto cleanup;
    lf->alpha = o->outlier_alpha;
    lf->crit = gsl_cdf_tdist_Pinv(1.0 - o->outlier_alpha / (2.0 * m), clean.dof);
    for (int j = 0; j < n; j++) {
        if (!used[j] || keep[j])
            continue;
        double e = y[j], h = 0.0;
        const double *x = X + (long)j * p;
        for (int q = 0; q < p; q++) {
            e -= x[q] * clean.coef[q];
            for (int u = 0; u < p; u++)
                h += x[q] * clean.cov[q * p + u] * x[u];
        }
        double t = e / sqrt(clean.s * clean.s + h);
        if (!(fabs(t) > lf->crit))
            continue;
        used[j] = 0;
        if (lf->n_out < FIT_MAX_OUT) {
            lf->out_row[lf->n_out] = j;
            lf->out_resid[lf->n_out] = e;
            lf->out_score[lf->n_out] = t;
        }
        lf->n_out++;
    }
cleanup:
    free(keep);
    free(r);
    return st;
}

static int count_used(const int *used, int n)
{
    int m = 0;
    for (int j = 0; j < n; j++)
        m += used[j] != 0;
    return m;
}

/* Robust fits: dependent columns are refused first (the robust iteration would only
 * fail on them), then the outliers are marked in used. */
static vc_status lin_robust(const double *X, const double *y, int n, int p, int m,
                            const vc_fit_options *o, int *used, linfit *lf, vc_error *err)
{
    double *Xc = malloc(sizeof(double) * (size_t)m * (size_t)p);
    if (!Xc)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the fit");
    for (int j = 0, r = 0; j < n; j++)
        if (used[j])
            memcpy(Xc + (long)(r++) * p, X + (long)j * p, sizeof(double) * (size_t)p);
    double cond = fit_cond(Xc, m, p);
    free(Xc);
    if (!(cond < 1e10))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "the regressors are linearly dependent (condition number %.3g)",
                            cond);
    return robust_mark(X, y, n, p, m, o, used, lf, err);
}

/* Ordinary least squares on the m used rows (GSL's SVD-based multifit), with the
 * coefficient covariance s^2 (X'X)^-1, R^2 and the residual scale. */
static vc_status lin_solve(const double *X, const double *y, int n, int p, int m,
                           const int *used, linfit *lf, vc_error *err)
{
    gsl_matrix *A = gsl_matrix_alloc((size_t)m, (size_t)p);
    gsl_vector *b = gsl_vector_alloc((size_t)m), *c = gsl_vector_alloc((size_t)p);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)m, (size_t)p);
    double *Xu = malloc(sizeof(double) * (size_t)m * (size_t)p);
    vc_status st = VC_OK;
    if (!A || !b || !c || !cov || !w || !Xu) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the fit");
        goto cleanup;
    }
    double ymean = 0.0;
    for (int j = 0, r = 0; j < n; j++) {
        if (!used[j])
            continue;
        for (int k = 0; k < p; k++) {
            gsl_matrix_set(A, (size_t)r, (size_t)k, X[(long)j * p + k]);
            Xu[(long)r * p + k] = X[(long)j * p + k];
        }
        gsl_vector_set(b, (size_t)r, y[j]);
        ymean += y[j];
        r++;
    }
    ymean /= m;
    lf->cond = fit_cond(Xu, m, p);
    if (!(lf->cond < 1e10)) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                          "the regressors are linearly dependent (condition number %.3g)",
                          lf->cond);
        goto cleanup;
    }
    double chisq = 0.0;
    int rc = gsl_multifit_linear(A, b, c, cov, &chisq, w);
    if (rc != GSL_SUCCESS) {
        st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "least squares failed: %s",
                          gsl_strerror(rc));
        goto cleanup;
    }
    for (int k = 0; k < p; k++) {
        lf->coef[k] = gsl_vector_get(c, (size_t)k);
        for (int q = 0; q < p; q++)
            lf->cov[k * p + q] = gsl_matrix_get(cov, (size_t)k, (size_t)q);
    }
    double sst = 0.0;
    for (int j = 0; j < n; j++)
        if (used[j])
            sst += (y[j] - ymean) * (y[j] - ymean);
    lf->n_used = m;
    lf->ssr = chisq;
    lf->sst = sst;
    lf->r2 = sst > 0.0 ? 1.0 - chisq / sst : 1.0;
    lf->dof = m - p;
    lf->s = sqrt(chisq / lf->dof);
cleanup:
    free(Xu);
    gsl_multifit_linear_free(w);
    gsl_matrix_free(cov);
    gsl_vector_free(c);
    gsl_vector_free(b);
    gsl_matrix_free(A);
    return st;
}

vc_status fit_linear(const double *X, const double *y, int n, int p, int robust,
                     const vc_fit_options *o, int *used, linfit *lf, vc_error *err)
{
    memset(lf, 0, sizeof *lf);
    lf->p = p;
    if (p < 1 || p > FIT_MAXP)
        return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "fit with %d parameters", p);
    int m = count_used(used, n);
    if (m < p + 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "%d points for %d parameters (at least %d needed)", m, p, p + 2);
    vc_status st;
    if (robust && (st = lin_robust(X, y, n, p, m, o, used, lf, err)) != VC_OK)
        return st;
    m = count_used(used, n);
    if (m < p + 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "%d points left after removing outliers, %d needed", m, p + 2);
    return lin_solve(X, y, n, p, m, used, lf, err);
}

vc_fit_result *fit_result_new(vc_fit_kind k, int n, int with_fit2)
{
    vc_fit_result *r = calloc(1, sizeof *r);
    if (!r)
        return NULL;
    r->kind = k;
    r->n_rows = n;
    size_t m = n > 0 ? (size_t)n : 1;
    r->x = calloc(m, sizeof(double));
    r->y = calloc(m, sizeof(double));
    r->yfit = calloc(m, sizeof(double));
    r->yfit2 = with_fit2 ? calloc(m, sizeof(double)) : NULL;
    r->used = calloc(m, sizeof(int));
    r->outlier_line = calloc(m, sizeof(int));
    if (!r->x || !r->y || !r->yfit || (with_fit2 && !r->yfit2) || !r->used || !r->outlier_line)
        vc_fit_result_free(&r);
    return r;
}

void vc_fit_result_free(vc_fit_result **r)
{
    if (!r || !*r)
        return;
    free((*r)->x);
    free((*r)->y);
    free((*r)->yfit);
    free((*r)->yfit2);
    free((*r)->used);
    free((*r)->outlier_line);
    free(*r);
    *r = NULL;
}

void fit_add_param(vc_fit_result *r, const char *name, const char *unit, double v, double se,
                   double tq)
{
    if (r->n_params >= VC_FIT_MAX_PARAMS)
        return;
    vc_fit_param *p = &r->param[r->n_params++];
    snprintf(p->name, sizeof p->name, "%s", name);
    snprintf(p->unit, sizeof p->unit, "%s", unit);
    p->value = v;
    p->se = se;
    p->lo = v - tq * se;
    p->hi = v + tq * se;
}

vc_status fit_finish(vc_fit_result *r, const vc_fit_data *d, const linfit *lf, const int *used,
                     vc_error *err)
{
    (void)err;
    r->n_points = lf->n_used;
    r->r2 = lf->r2;
    r->dof = lf->dof;
    r->rms = lf->n_used > 0 ? sqrt(lf->ssr / lf->n_used) : 0.0;
    r->n_outliers = 0;
    for (int j = 0; j < d->n; j++) {
        r->used[j] = used[j] != 0;
        if (!used[j])
            r->outlier_line[r->n_outliers++] = fit_line(d, j);
    }
    r->screened = lf->screened;
    r->outlier_crit = lf->crit;
    r->outlier_alpha = lf->alpha;
    r->scale_robust = lf->scale_robust;
    r->n_outliers_shown = lf->n_out < FIT_MAX_OUT ? lf->n_out : FIT_MAX_OUT;
    for (int i = 0; i < r->n_outliers_shown; i++) {
        r->outlier_shown_line[i] = fit_line(d, lf->out_row[i]);
        r->outlier_resid[i] = lf->out_resid[i];
        r->outlier_score[i] = lf->out_score[i];
    }
    return VC_OK;
}

const vc_fit_param *vc_fit_param_get(const vc_fit_result *r, const char *name)
{
    for (int i = 0; r && i < r->n_params; i++)
        if (strcmp(r->param[i].name, name) == 0)
            return &r->param[i];
    return NULL;
}

vc_status vc_fit_run(vc_fit_kind k, const vc_fit_data *d, const vc_fit_options *o,
                     vc_fit_result **out, vc_error *err)
{
    *out = NULL;
    vc_fit_options def;
    if (!o) {
        vc_fit_options_default(&def);
        o = &def;
    }
    if (!(o->confidence > 0.0 && o->confidence < 1.0))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "confidence %g (expected in (0, 1))",
                            o->confidence);
    vc_status s;
    switch (k) {
    case VC_FIT_KF:
    case VC_FIT_R: s = fit_kf_r(k, d, o, out, err); break;
    case VC_FIT_L: s = fit_step_l(d, o, out, err); break;
    case VC_FIT_DYNAMIC: s = fit_dynamic(d, o, out, err); break;
    case VC_FIT_KFX: s = fit_kfx(d, o, out, err); break;
    case VC_FIT_HALL: s = fit_hall(d, o, out, err); break;
    default: return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "unknown fit kind %d", (int)k);
    }
    /* Errors without a location belong to the record as a whole. */
    if (s != VC_OK && err && err->file[0] == '\0' && d->file) {
        snprintf(err->file, sizeof err->file, "%s", d->file);
        if (err->line == 0)
            err->line = d->header_line;
    }
    if (s != VC_OK)
        vc_fit_result_free(out);
    return s;
}

/* Two estimates of the same constant with independent errors: difference with
 * se = sqrt(se_a^2 + se_b^2), normal interval and two-sided p-value. */
void vc_fit_compare(const vc_fit_param *force, const vc_fit_param *emf, double confidence,
                    vc_fit_comparison *out)
{
    memset(out, 0, sizeof *out);
    out->diff = force->value - emf->value;
    out->diff_se = sqrt(force->se * force->se + emf->se * emf->se);
    double zq = gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * confidence);
    out->lo = out->diff - zq * out->diff_se;
    out->hi = out->diff + zq * out->diff_se;
    double mean = 0.5 * (force->value + emf->value);
    out->rel_diff = mean != 0.0 ? out->diff / mean : (double)NAN;
    out->z = out->diff_se > 0.0 ? out->diff / out->diff_se : HUGE_VAL;
    out->p_value = isfinite(out->z) ? 2.0 * gsl_cdf_ugaussian_Q(fabs(out->z)) : 0.0;
    out->agree = out->p_value >= 1.0 - confidence;
}
