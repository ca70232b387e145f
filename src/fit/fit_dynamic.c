/* fit_dynamic.c - R, L and Kf jointly from a dynamic record of V, i and x (eq. 4).
 *
 * Model: V = R i + L di/dt + Kf v (paper eq. 4, v = dx/dt), linear in (R, L, Kf).
 * The derivatives come from the paper's centred linear-regression filter
 * (profiles/lrfilter.h, a least-squares line over W samples, W odd, h the step):
 *     D[g]_j = sum_{q=-M..M} q g_{j+q} / (h S2),   M = (W-1)/2,  S2 = sum q^2.
 * Summation by parts gives the exact identity
 *     D[g]_j = sum_{k=-M+1..M} e_k (g_{j+k} - g_{j+k-1}) / h,  e_k = -sum_{q<k} q / S2,
 * with e_k >= 0 and sum e_k = 1 (a discrete parabolic window). Since
 * g_{j+k} - g_{j+k-1} is the integral of g' over that sample interval, D[g] is exactly
 * the e-weighted sum of the interval means of g', i.e. D[g] = E[g'] with
 *     E[f]_j = sum_k e_k (mean of f over [t_{j+k-1}, t_{j+k}]).
 * So V and i are smoothed by the same E, each interval mean taken by the fourth-order
 * rule (-f_{-1} + 13 f_0 + 13 f_1 - f_2) / 24 (exact for cubics; the trapezoid's
 * h^2/12 error would bias L and Kf by 1e-3 at 170 Hz and 10 kHz), and
 * E[V] = R E[i] + L D[i] + Kf D[x] holds to O(h^4) whatever the window: no lag or
 * attenuation bias from the filter. Only rows whose stencil lies inside the record
 * are used.
 *
 * Errors in variables: the filtered regressors carry the sensors' noise, which would
 * bias plain least squares towards zero; corrected least squares removes it (see the
 * comment at the correction). Intervals: the residual is dominated by differentiated
 * noise whose sum over the record telescopes, so a sample HAC estimate would be a small
 * difference of large lags; the covariance is instead computed from the white-noise
 * model of V, i and x with levels estimated from the record (model_cov), plus the
 * uncertainty of those levels, widened by the ratio of observed to predicted residual
 * variance when it exceeds 1.5 (with a warning), and Student t quantiles. Conditioning:
 * the condition number of [E[i], D[i], D[x]] with unit-norm columns; above cond_warn
 * the terms are not excited independently (e.g. a free coil whose velocity follows its current). */
#include "fit/fit_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "profiles/lrfilter.h"

static vc_status check_col(const vc_fit_data *d, int k, const char *name, const char *what,
                           vc_error *err)
{
    double lo, hi, mean;
    fit_range(d, k, &lo, &hi, &mean);
    if (!(hi - lo > 1e-9 * fmax(fabs(lo), fabs(hi))) || hi == lo)
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->header_line,
                            "%s is constant (%g in every row): %s", name, lo, what);
    return VC_OK;
}

/* Sandwich covariance B S B with S the long-run covariance of the score rows G
 * (m x p): sum over lags up to `lag` of G_t G_{t-l}', kernel 0 truncated, 1 Bartlett.
 * Returns 0 if a variance is not positive. */
static int hac_cov(const double *G, int m, int p, const double *B, int lag, int bartlett,
                   double *cov)
{
    double S[FIT_MAXP * FIT_MAXP] = {0};
    for (int l = 0; l <= lag && l < m; l++) {
        double wl = bartlett ? 1.0 - l / (lag + 1.0) : 1.0;
        double Gl[FIT_MAXP * FIT_MAXP] = {0};
        for (int t = l; t < m; t++)
            for (int a = 0; a < p; a++)
                for (int b = 0; b < p; b++)
                    Gl[a * p + b] += G[(long)t * p + a] * G[(long)(t - l) * p + b];
        for (int a = 0; a < p; a++)
            for (int b = 0; b < p; b++)
                S[a * p + b] += l == 0 ? Gl[a * p + b] : wl * (Gl[a * p + b] + Gl[b * p + a]);
    }
    double T[FIT_MAXP * FIT_MAXP] = {0};
    for (int a = 0; a < p; a++)
        for (int b = 0; b < p; b++)
            for (int c = 0; c < p; c++)
                T[a * p + b] += B[a * p + c] * S[c * p + b];
    double corr = (double)m / (m - p);
    int ok = 1;
    for (int a = 0; a < p; a++) {
        for (int b = 0; b < p; b++) {
            double v = 0.0;
            for (int c = 0; c < p; c++)
                v += T[a * p + c] * B[c * p + b];
            cov[a * p + b] = corr * v;
        }
        ok = ok && cov[a * p + a] > 0.0;
    }
    return ok;
}

/* Inverse of a symmetric 3 x 3 matrix; 0 unless positive definite. */
static int inverse3(const double *A, double *inv)
{
    double a = A[0], b = A[1], c = A[2], d = A[4], e = A[5], f = A[8];
    double c0 = d * f - e * e, c1 = c * e - b * f, c2 = b * e - c * d;
    double det = a * c0 + b * c1 + c * c2;
    if (!(a > 0.0) || !(a * d - b * b > 0.0) || !(det > 0.0))
        return 0;
    inv[0] = c0 / det;
    inv[1] = inv[3] = c1 / det;
    inv[2] = inv[6] = c2 / det;
    inv[4] = (a * f - c * c) / det;
    inv[5] = inv[7] = (b * c - a * e) / det;
    inv[8] = (a * d - b * b) / det;
    return 1;
}

static int cmp_double(const void *pa, const void *pb)
{
    double a = *(const double *)pa, b = *(const double *)pb;
    return (a > b) - (a < b);
}

/* White-noise RMS of g from its fourth differences: var(Delta^4 n) = 70 sigma^2 for
 * white n; the median absolute value (/0.6745) keeps spikes and residual signal out. */
static double noise_sigma(const double *g, int n, double *tmp)
{
    int k = 0;
    for (int j = 2; j < n - 2; j++)
        tmp[k++] = fabs(g[j + 2] - 4.0 * g[j + 1] + 6.0 * g[j] - 4.0 * g[j - 1] + g[j - 2]);
    if (k == 0)
        return 0.0;
    qsort(tmp, (size_t)k, sizeof(double), cmp_double);
    double med = k % 2 ? tmp[k / 2] : 0.5 * (tmp[k / 2 - 1] + tmp[k / 2]);
    return med / 0.6745 / sqrt(70.0);
}

/* Model-based covariance of the corrected scores sum_t psi_t, psi_t = x_t e_t + S_uu b,
 * for white Gaussian noise of RMS sv, si, sx on V, i, x. Each noise enters e and the
 * regressors through stencil weights over q = -(M+1)..M+1 (index q + M + 1, L = W + 2):
 * V: e += sw; i: e -= R sw + L dw, u0 = sw, u1 = dw; x: e -= Kf dw, u2 = dw. The part
 * linear in the noise, sum_t xbar_t e_t = sum_s n_s g_s with g = xbar correlated with the
 * e-weights, has variance sum_k s_k^2 sum_s g_s g_s'; the quadratic part sum_t u_t e_t
 * (Isserlis' theorem) has m sum_l [C_uaub(l) C_ee(l) + C_uae(l) C_eub(l)] with
 * C_pr(l) = E[p_t r_{t+l}]; g is formed from the observed regressors, whose noise adds
 * the first of these products on average, so only the second is added. Third moments
 * vanish, so the parts add. Returns C_ee(0), the residual variance the noise model
 * predicts. */
static double model_cov(const double *X, int m, int n, int L, const double *sw,
                        const double *dw, const double *beta, double sv, double si, double sx,
                        double *S, double *g)
{
    enum { NK = 3 };
    double var[NK] = {sv * sv, si * si, sx * sx};
    double *we = calloc((size_t)NK * (size_t)L * 4, sizeof(double));
    if (!we)
        return -1.0;
    double *wu = we + NK * L; /* wu[(k * 3 + a) * L + q] */
    for (int q = 0; q < L; q++) {
        we[0 * L + q] = sw[q];
        we[1 * L + q] = -(beta[0] * sw[q] + beta[1] * dw[q]);
        we[2 * L + q] = -beta[2] * dw[q];
        wu[(1 * 3 + 0) * L + q] = sw[q];
        wu[(1 * 3 + 1) * L + q] = dw[q];
        wu[(2 * 3 + 2) * L + q] = dw[q];
    }
    memset(S, 0, 9 * sizeof(double));
    for (int k = 0; k < NK; k++) {
        memset(g, 0, sizeof(double) * 3 * (size_t)n);
        for (int t = 0; t < m; t++)
            for (int q = 0; q < L; q++)
                for (int a = 0; a < 3; a++)
                    g[a * n + t + q] += X[3 * t + a] * we[k * L + q];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b <= a; b++) {
                double acc = 0.0;
                for (int j = 0; j < n; j++)
                    acc += g[a * n + j] * g[b * n + j];
                S[a * 3 + b] += var[k] * acc;
            }
    }
    /* C_pr(l) = sum_k var_k sum_q p_k[q] r_k[q + l] */
#define CPR(P, R, l, out)                                                                    \
    do {                                                                                     \
        double c_ = 0.0;                                                                     \
        for (int k_ = 0; k_ < NK; k_++)                                                      \
            for (int q_ = 0; q_ < L; q_++)                                                   \
                if (q_ + (l) >= 0 && q_ + (l) < L)                                           \
                    c_ += var[k_] * (P)[k_ * pstride + q_] * (R)[k_ * rstride + q_ + (l)];   \
        (out) = c_;                                                                          \
    } while (0)
    double cee0 = 0.0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b <= a; b++) {
            double acc = 0.0;
            for (int l = -(L - 1); l <= L - 1; l++) {
                double cab, cee, cae, ceb;
                int pstride = 3 * L, rstride = 3 * L;
                CPR(wu + a * L, wu + b * L, l, cab);
                pstride = L;
                rstride = L;
                CPR(we, we, l, cee);
                if (l == 0)
                    cee0 = cee;
                pstride = 3 * L;
                rstride = L;
                CPR(wu + a * L, we, l, cae);
                pstride = L;
                rstride = 3 * L;
                CPR(we, wu + b * L, l, ceb);
                /* the first product is already in the linear part, whose g uses the
                 * observed (noisy) regressors: E[sum g^2] adds exactly m sum C_uaub C_ee */
                (void)cab;
                acc += cae * ceb;
            }
            S[a * 3 + b] += m * acc;
        }
#undef CPR
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++)
            S[a * 3 + b] = S[b * 3 + a];
    free(we);
    return cee0;
}

/* Working state of one dynamic fit: the record's columns, the filtered rows and the
 * corrected least-squares solution with its covariance. */
typedef struct {
    int n, W, M, m, Ls;
    double h, S2;
    double *buf, *X, *y, *e, *wk, *G;
    int *used;
    double *V, *I, *x, *di, *v;
    double sw[VC_LRF_MAX_WINDOW + 4], dw[VC_LRF_MAX_WINDOW + 4];
    double si, sx, ss2, dd2, suu[3], Ainv[9], beta[3], ssr, ratio, cov[9];
    linfit lf;
} dyn_work;

/* Enough rows, time increasing and uniformly sampled, current and position moving. */
static vc_status dyn_check_record(const vc_fit_data *d, double *h_out, vc_error *err)
{
    int n = d->n;
    if (n < 50)
        return vc_error_set(err, VC_ERR_INPUT, d->file,
                            n > 0 ? fit_line(d, n - 1) : d->header_line,
                            "%d data rows, too few for a dynamic fit (at least 50)", n);
    for (int j = 1; j < n; j++)
        if (!(fit_at(d, 0, j) > fit_at(d, 0, j - 1)))
            return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, j),
                                "t_s does not increase (%.17g after %.17g)", fit_at(d, 0, j),
                                fit_at(d, 0, j - 1));
    double h = (fit_at(d, 0, n - 1) - fit_at(d, 0, 0)) / (n - 1);
    for (int j = 1; j < n; j++) {
        double dt = fit_at(d, 0, j) - fit_at(d, 0, j - 1);
        if (fabs(dt - h) > 0.01 * h)
            return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, j),
                                "t_s is not uniformly sampled (step %.6g s, mean %.6g s): the "
                                "regression filter needs a constant step",
                                dt, h);
    }
    *h_out = h;
    vc_status st;
    if ((st = check_col(d, 2, "i_A", "the R and L terms are not excited", err)) != VC_OK)
        return st;
    return check_col(d, 3, "x_m",
                     "v = dx/dt is zero, so the back-EMF term Kf v is not excited (move "
                     "the key during the record)",
                     err);
}

/* Filter window W (odd, 5..max, default about 1 ms) and the rows it leaves. */
static vc_status dyn_window(const vc_fit_data *d, const vc_fit_options *o, dyn_work *w,
                            vc_error *err)
{
    int W = o->filter_window;
    if (W <= 0)
        W = (int)lround(1e-3 / w->h);
    if (W % 2 == 0)
        W++;
    if (W < 5)
        W = 5;
    if (W > VC_LRF_MAX_WINDOW)
        W = VC_LRF_MAX_WINDOW - (VC_LRF_MAX_WINDOW % 2 == 0);
    w->W = W;
    w->M = (W - 1) / 2;
    if (w->n < 3 * W)
        return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, w->n - 1),
                            "%d rows, fewer than 3 filter windows of %d samples", w->n, W);
    w->m = w->n - 2 * w->M - 2;
    w->Ls = W + 2;
    return VC_OK;
}

static vc_status dyn_alloc(const vc_fit_data *d, dyn_work *w, vc_error *err)
{
    size_t n = (size_t)w->n, m = (size_t)w->m;
    w->buf = malloc(sizeof(double) * n * 7);
    w->X = malloc(sizeof(double) * m * 3);
    w->y = malloc(sizeof(double) * m);
    w->e = malloc(sizeof(double) * n);
    w->wk = malloc(sizeof(double) * (size_t)w->W);
    w->used = malloc(sizeof(int) * m);
    w->G = malloc(sizeof(double) * n * 3);
    if (!w->buf || !w->X || !w->y || !w->e || !w->wk || !w->used || !w->G)
        return vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
    w->V = w->buf;
    w->I = w->buf + n;
    w->x = w->buf + 2 * n;
    w->di = w->buf + 3 * n;
    w->v = w->buf + 4 * n;
    return VC_OK;
}

static void dyn_work_free(dyn_work *w)
{
    free(w->G);
    free(w->used);
    free(w->wk);
    free(w->e);
    free(w->y);
    free(w->X);
    free(w->buf);
}

/* Rows [E[i], D[i], D[x]] -> E[V] (the header's identity), then plain least squares. */
static vc_status dyn_regressors(const vc_fit_data *d, const vc_fit_options *o, dyn_work *w,
                                vc_error *err)
{
    int n = w->n, M = w->M;
    double *V = w->V, *I = w->I, *wk = w->wk;
    for (int j = 0; j < n; j++) {
        V[j] = fit_at(d, 1, j);
        I[j] = fit_at(d, 2, j);
        w->x[j] = fit_at(d, 3, j);
    }
    vc_status st;
    if ((st = vc_lrf_centred(I, n, w->h, w->W, VC_LRF_LINE, NULL, w->di, NULL, err)) != VC_OK ||
        (st = vc_lrf_centred(w->x, n, w->h, w->W, VC_LRF_LINE, NULL, w->v, NULL, err)) != VC_OK)
        return st;
    /* e_k for k = -M+1..M stored at wk[k + M - 1]. */
    double S2 = 0.0;
    for (int q = -M; q <= M; q++)
        S2 += (double)q * q;
    w->S2 = S2;
    double acc = 0.0;
    for (int k = -M + 1; k <= M; k++) {
        acc += -(double)(k - 1) / S2;
        wk[k + M - 1] = acc;
    }
    for (int j = M + 1; j < n - M - 1; j++) {
        double ev = 0.0, ei = 0.0;
        for (int k = -M + 1; k <= M; k++) {
            double wgt = wk[k + M - 1] / 24.0;
            ev += wgt * (13.0 * (V[j + k] + V[j + k - 1]) - V[j + k + 1] - V[j + k - 2]);
            ei += wgt * (13.0 * (I[j + k] + I[j + k - 1]) - I[j + k + 1] - I[j + k - 2]);
        }
        int row = j - M - 1;
        w->X[3 * row] = ei;
        w->X[3 * row + 1] = w->di[j];
        w->X[3 * row + 2] = w->v[j];
        w->y[row] = ev;
        w->used[row] = 1;
    }
    return fit_linear(w->X, w->y, w->m, 3, 0, o, w->used, &w->lf, err);
}

/* Errors in variables: the filtered regressors carry the sensors' noise, which
 * biases least squares towards zero by about var(noise)/var(signal), more where
 * the regressors correlate (measured: 6e-4 on Kf for 1 um on x at 10 kHz over 11
 * samples, 3 standard errors for the sample record). Corrected least
 * squares (Fuller, Measurement Error Models, 1987, 2.2): beta = (X'X - m S_uu)^-1 X'y,
 * S_uu the regressor-noise covariance, diagonal here since E is symmetric and D
 * antisymmetric: (s_i^2 sum s_q^2, s_i^2 sum d_q^2, s_x^2 sum d_q^2), with the
 * white-noise levels s_i, s_x of i and x estimated from their fourth differences. */
static vc_status dyn_corrected_ls(const vc_fit_data *d, dyn_work *w, vc_error *err)
{
    int n = w->n, M = w->M, m = w->m, Ls = w->Ls;
    double h = w->h, S2 = w->S2, *X = w->X, *y = w->y, *sw = w->sw;
    double si = noise_sigma(w->I, n, w->e), sx = noise_sigma(w->x, n, w->e);
    double ss2 = 0.0, dd2 = 1.0 / (h * h * S2);
    for (int k = -M + 1; k <= M; k++) {
        double cw = w->wk[k + M - 1] / 24.0;
        sw[k + M + 1] += 13.0 * cw;
        sw[k - 1 + M + 1] += 13.0 * cw;
        sw[k + 1 + M + 1] -= cw;
        sw[k - 2 + M + 1] -= cw;
    }
    for (int q = -M; q <= M; q++)
        w->dw[q + M + 1] = q / (h * S2);
    for (int q = 0; q < Ls; q++)
        ss2 += sw[q] * sw[q];
    w->si = si;
    w->sx = sx;
    w->ss2 = ss2;
    w->dd2 = dd2;
    w->suu[0] = si * si * ss2;
    w->suu[1] = si * si * dd2;
    w->suu[2] = sx * sx * dd2;
    double A[9] = {0}, bvec[3] = {0};
    for (int t = 0; t < m; t++)
        for (int a = 0; a < 3; a++) {
            bvec[a] += X[3 * t + a] * y[t];
            for (int b = 0; b < 3; b++)
                A[a * 3 + b] += X[3 * t + a] * X[3 * t + b];
        }
    for (int a = 0; a < 3; a++)
        A[a * 4] -= m * w->suu[a];
    double *Ainv = w->Ainv, *beta = w->beta;
    if (!inverse3(A, Ainv))
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->header_line,
                            "the sensor noise (i %.3g A, x %.3g m RMS) swamps the derivative "
                            "terms: use a longer --window or a cleaner record",
                            si, sx);
    for (int a = 0; a < 3; a++)
        beta[a] = Ainv[a * 3] * bvec[0] + Ainv[a * 3 + 1] * bvec[1] + Ainv[a * 3 + 2] * bvec[2];
    double ssr = 0.0;
    for (int t = 0; t < m; t++) {
        w->e[t] = y[t] - (beta[0] * X[3 * t] + beta[1] * X[3 * t + 1] + beta[2] * X[3 * t + 2]);
        ssr += w->e[t] * w->e[t];
    }
    w->ssr = ssr;
    return VC_OK;
}

/* Covariance from the sensor-noise model (scaled by the observed/predicted residual
 * variance above 1.5), plus the uncertainty of the noise levels themselves. */
static void dyn_model_covariance(const vc_fit_data *d, const vc_fit_options *o, dyn_work *w,
                                 const double *Sm)
{
    int n = w->n, m = w->m;
    const double *Ainv = w->Ainv, *beta = w->beta;
    double *cov = w->cov, ratio = w->ratio;
    double scale = ratio > 1.5 ? ratio : 1.0, T[9] = {0};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            for (int c = 0; c < 3; c++)
                T[a * 3 + b] += Ainv[a * 3 + c] * Sm[c * 3 + b];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double sum = 0.0;
            for (int c = 0; c < 3; c++)
                sum += T[a * 3 + c] * Ainv[c * 3 + b];
            cov[a * 3 + b] = scale * sum * m / (m - 3.0);
        }
    /* The noise levels are estimates too: the correction moves beta by
     * dbeta/ds_x^2 = m dd2 beta_2 Ainv[:,2] and dbeta/ds_i^2 = m (ss2 beta_0 Ainv[:,0]
     * + dd2 beta_1 Ainv[:,1]); a MAD of fourth differences gives var(s^2) of about
     * 14 s^4 / n (5.25 s^4 / n for the mean square of the MA(4) differences, over the
     * MAD's Gaussian efficiency 0.37). */
    double gx[3], gi[3], vx = 14.0 * pow(w->sx, 4) / n, vi = 14.0 * pow(w->si, 4) / n;
    for (int a = 0; a < 3; a++) {
        gx[a] = m * w->dd2 * beta[2] * Ainv[a * 3 + 2];
        gi[a] = m * (w->ss2 * beta[0] * Ainv[a * 3] + w->dd2 * beta[1] * Ainv[a * 3 + 1]);
    }
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            cov[a * 3 + b] += vx * gx[a] * gx[b] + vi * gi[a] * gi[b];
    if (ratio > 1.5 && o->log) {
        char msg[300];
        snprintf(msg, sizeof msg,
                 "%s: residual RMS %.3g V is %.2g times what the sensor noise explains: "
                 "unmodelled dynamics or coloured noise; intervals widened by %.2g",
                 d->file ? d->file : "record", sqrt(w->ssr / m), sqrt(ratio), sqrt(ratio));
        o->log(1, msg, o->log_user);
    }
}

/* Covariance: the sensor-noise model (exact for white noise on V, i, x, whose
 * differentiated part telescopes: a sample HAC estimate of it is dominated by
 * cancelling lags); the HAC sandwich when the model cannot be formed. */
static vc_status dyn_covariance(const vc_fit_data *d, const vc_fit_options *o, dyn_work *w,
                                vc_error *err)
{
    int n = w->n, m = w->m;
    const double *X = w->X, *y = w->y, *beta = w->beta;
    double Sm[9], sv = noise_sigma(w->V, n, w->e);
    for (int t = 0; t < m; t++)
        w->e[t] = y[t] - (beta[0] * X[3 * t] + beta[1] * X[3 * t + 1] + beta[2] * X[3 * t + 2]);
    double cee0 = model_cov(X, m, n, w->Ls, w->sw, w->dw, beta, sv, w->si, w->sx, Sm, w->G);
    if (cee0 < 0.0) /* its workspace: not a reason to fall back to HAC silently */
        return vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
    w->ratio = cee0 > 0.0 ? w->ssr / m / cee0 : HUGE_VAL;
    if (cee0 > 0.0) {
        dyn_model_covariance(d, o, w, Sm);
        return VC_OK;
    }
    for (int t = 0; t < m; t++)
        for (int a = 0; a < 3; a++)
            w->G[3 * t + a] = X[3 * t + a] * w->e[t] + w->suu[a] * beta[a];
    if (!hac_cov(w->G, m, 3, w->Ainv, w->W + 2, 0, w->cov) &&
        !hac_cov(w->G, m, 3, w->Ainv, 2 * w->W + 4, 1, w->cov))
        memcpy(w->cov, w->lf.cov, sizeof w->cov);
    return VC_OK;
}

/* Parameters, the conditioning warning and the plotted series. */
static void dyn_fill_result(const vc_fit_data *d, const vc_fit_options *o, dyn_work *w,
                            vc_fit_result *r)
{
    int n = w->n, M = w->M, m = w->m;
    linfit *lf = &w->lf;
    r->dyn.noise_ratio = sqrt(w->ratio);
    lf->coef[0] = w->beta[0];
    lf->coef[1] = w->beta[1];
    lf->coef[2] = w->beta[2];
    lf->ssr = w->ssr;
    lf->r2 = lf->sst > 0.0 ? 1.0 - w->ssr / lf->sst : 1.0;
    r->dyn.sigma_i_A = w->si;
    r->dyn.sigma_x_m = w->sx;
    double tq = fit_tq(o->confidence, lf->dof);
    fit_add_param(r, "R", "ohm", lf->coef[0], sqrt(w->cov[0]), tq);
    fit_add_param(r, "L", "H", lf->coef[1], sqrt(w->cov[4]), tq);
    fit_add_param(r, "Kf", "N_per_A", lf->coef[2], sqrt(w->cov[8]), tq);
    r->dyn.window = w->W;
    r->dyn.cond = lf->cond;
    r->dyn.ill_conditioned = lf->cond > o->cond_warn;
    if (r->dyn.ill_conditioned && o->log) {
        char msg[400];
        snprintf(msg, sizeof msg,
                 "%s: poorly conditioned record: condition number %.3g of [i, di/dt, v] "
                 "(warning above %.3g): current, its rate and the velocity are not excited "
                 "independently, so R, L and Kf trade off (wide intervals)",
                 d->file ? d->file : "record", lf->cond, o->cond_warn);
        o->log(1, msg, o->log_user);
    }
    for (int j = 0; j < n; j++) {
        r->x[j] = fit_at(d, 0, j);
        int row = j - M - 1;
        if (row >= 0 && row < m) {
            r->y[j] = w->y[row];
            r->yfit[j] = w->y[row] - w->e[row];
        } else {
            r->y[j] = w->V[j];
            r->yfit[j] = lf->coef[0] * w->I[j] + lf->coef[1] * w->di[j] + lf->coef[2] * w->v[j];
        }
    }
    /* rows outside the filter's full windows are not fitted (they are not outliers) */
    for (int j = 0; j < n; j++)
        r->used[j] = j - M - 1 >= 0 && j - M - 1 < m;
    r->n_points = lf->n_used;
    r->n_outliers = 0;
    r->r2 = lf->r2;
    r->dof = lf->dof;
    r->rms = sqrt(lf->ssr / lf->n_used);
    snprintf(r->resid_unit, sizeof r->resid_unit, "V");
    r->xlabel = "time t (s)";
    r->ylabel = "smoothed voltage V (V)";
}

vc_status fit_dynamic(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                      vc_error *err)
{
    dyn_work w = {0};
    w.n = d->n;
    vc_status st;
    if ((st = dyn_check_record(d, &w.h, err)) != VC_OK ||
        (st = dyn_window(d, o, &w, err)) != VC_OK)
        return st;
    vc_fit_result *r = NULL;
    if ((st = dyn_alloc(d, &w, err)) != VC_OK)
        goto cleanup;
    if (!(r = fit_result_new(VC_FIT_DYNAMIC, w.n, 0))) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto cleanup;
    }
    if ((st = dyn_regressors(d, o, &w, err)) != VC_OK ||
        (st = dyn_corrected_ls(d, &w, err)) != VC_OK ||
        (st = dyn_covariance(d, o, &w, err)) != VC_OK)
        goto cleanup;
    dyn_fill_result(d, o, &w, r);
    *out = r;
    r = NULL;
cleanup:
    vc_fit_result_free(&r);
    dyn_work_free(&w);
    return st;
}
