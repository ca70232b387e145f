/* fit_shape.c - position-dependent fits: Kf(x) at constant current (paper Fig. 16)
 * and the Hall-pair position calibration (paper 2.3, eq. 2, Figs. 6 and 7).
 *
 * kfx: F = i Kf(x) [+ F0], Kf(x) = sum_j c_j u^j with u = (x - x_mid) / (half the
 * measured stroke) for conditioning. F0 (weight, friction) is fitted only when the
 * record holds at least two current levels (spread above 10 % of |i|max); at one
 * current it cannot be told from Kf and is taken as 0. The order is chosen by the
 * Bayesian information criterion, BIC = n ln(SSR/n) + p ln n (Schwarz, Ann. Stat. 6
 * (1978) 461), over orders 0..kfx_max_order, after outliers are marked once by the
 * robust fit at the highest order. Reported: the centre (the maximum of Kf over the
 * measured stroke), Kf there, the loss 1 - Kf(end)/Kf(centre) at both stroke ends
 * (paper: about 6 %), each with a delta-method interval, and the stroke limit: the
 * positions on either side of the centre where Kf falls to kfx_limit (0.82) of the
 * centre value, or "beyond the measured stroke" when it does not within the data (a
 * polynomial is not extrapolated).
 *
 * hall: eq. 2 makes U_combined = k' (U_front^2 - U_rear^2) linear in the position;
 * with the laser reference x the calibration is the linear map
 * x = k s + x0, s = U_front^2 - U_rear^2 (k in m/V^2 merges eq. 2's k' and the
 * conversion to position). Why it is nearly linear: two sensors in opposition,
 * U_f = U_q + a x + b x^2 + ..., U_r = U_q - a x + b x^2 - ..., so
 * U_f^2 - U_r^2 = (U_f - U_r)(U_f + U_r) cancels the even terms. Reported: k, x0,
 * the largest deviation of the reference from the map in % of the measured range
 * (paper: 8 % with hysteresis, Fig. 7), and a polynomial map x = sum c_j s^j (order
 * by BIC over 2..5, or as asked) that removes the static nonlinearity; hysteresis
 * (a lag between reference and sensors) is not a function of s and remains. */
#include "fit/fit_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static vc_status check_var(const double *v, int n, const char *name, const vc_fit_data *d,
                           const char *what, vc_error *err)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int j = 0; j < n; j++) {
        lo = fmin(lo, v[j]);
        hi = fmax(hi, v[j]);
    }
    if (!(hi - lo > 1e-9 * fmax(fabs(lo), fabs(hi))) || hi == lo)
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->header_line,
                            "%s is constant (%g in every row): %s", name, lo, what);
    return VC_OK;
}

static double poly(const double *c, int order, double u)
{
    double s = 0.0;
    for (int j = order; j >= 0; j--)
        s = s * u + c[j];
    return s;
}

/* Variance of g' c for the polynomial block of a covariance (p x p, offset col0). */
static double quad(const double *cov, int p, int col0, const double *g, int m)
{
    double v = 0.0;
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++)
            v += g[a] * cov[(col0 + a) * p + col0 + b] * g[b];
    return v > 0.0 ? v : 0.0;
}

/* Design rows for order `ord`: [w u^0 .. w u^ord, (1 if offset)]. */
static void design(const double *u, const double *w, int n, int ord, int offset, double *X)
{
    int p = ord + 1 + offset;
    for (int j = 0; j < n; j++) {
        double pw = 1.0;
        for (int q = 0; q <= ord; q++) {
            X[(long)j * p + q] = w[j] * pw;
            pw *= u[j];
        }
        if (offset)
            X[(long)j * p + ord + 1] = 1.0;
    }
}

/* The outlier screening of src into dst (a plain fit leaves dst's empty). */
static void keep_screening(linfit *dst, const linfit *src)
{
    dst->screened = src->screened;
    dst->scale_robust = src->scale_robust;
    dst->crit = src->crit;
    dst->alpha = src->alpha;
    dst->n_out = src->n_out;
    memcpy(dst->out_row, src->out_row, sizeof src->out_row);
    memcpy(dst->out_resid, src->out_resid, sizeof src->out_resid);
    memcpy(dst->out_score, src->out_score, sizeof src->out_score);
}

/* Choose the order by BIC on the used rows; returns the final fit in lf, with the
 * screening of the robust fit at the highest order. */
static vc_status fit_poly_bic(const double *u, const double *w, const double *y, int n, int omin,
                              int omax, int offset, int robust, const vc_fit_options *o,
                              int *used, double *bic, int *order, linfit *lf, double *X,
                              vc_error *err)
{
    vc_status st;
    linfit screen;
    memset(&screen, 0, sizeof screen);
    for (int j = 0; j < n; j++)
        used[j] = 1;
    if (robust) {
        design(u, w, n, omax, offset, X);
        if ((st = fit_linear(X, y, n, omax + 1 + offset, 1, o, used, &screen, err)) != VC_OK)
            return st;
    }
    int m = 0;
    for (int j = 0; j < n; j++)
        m += used[j];
    double best = HUGE_VAL;
    *order = omin;
    for (int ord = omin; ord <= omax; ord++) {
        int p = ord + 1 + offset;
        design(u, w, n, ord, offset, X);
        if ((st = fit_linear(X, y, n, p, 0, o, used, lf, err)) != VC_OK)
            return st;
        double ssr = lf->ssr > 1e-300 ? lf->ssr : 1e-300;
        bic[ord] = m * log(ssr / m) + p * log((double)m);
        if (bic[ord] < best - 1e-12) {
            best = bic[ord];
            *order = ord;
        }
    }
    design(u, w, n, *order, offset, X);
    st = fit_linear(X, y, n, *order + 1 + offset, 0, o, used, lf, err);
    keep_screening(lf, &screen);
    return st;
}

/* Working state of one Kf(x) fit. */
typedef struct {
    double *x, *u, *w, *F; /* position, scaled position, current, force (n each) */
    double xmin, xmax, imin, imax, imean, xm, half;
    int offset, omax, order, p;
    double uc, pc; /* centre (scaled) and Kf there */
    linfit lf;
} kfx_work;

/* Columns into k's arrays, the checks on them, whether F0 is fitted, the scaled u. */
static vc_status kfx_load(const vc_fit_data *d, kfx_work *k, vc_error *err)
{
    int n = d->n;
    double *x = k->x, *w = k->w;
    k->xmin = HUGE_VAL;
    k->xmax = -HUGE_VAL;
    k->imin = HUGE_VAL;
    k->imax = -HUGE_VAL;
    k->imean = 0.0;
    for (int j = 0; j < n; j++) {
        x[j] = fit_at(d, 0, j);
        w[j] = fit_at(d, 1, j);
        k->F[j] = fit_at(d, 2, j);
        k->xmin = fmin(k->xmin, x[j]);
        k->xmax = fmax(k->xmax, x[j]);
        k->imin = fmin(k->imin, w[j]);
        k->imax = fmax(k->imax, w[j]);
        k->imean += w[j];
    }
    k->imean /= n;
    vc_status st;
    if ((st = check_var(x, n, "x_m", d, "Kf(x) needs several positions", err)) != VC_OK)
        return st;
    double iabs = fmax(fabs(k->imin), fabs(k->imax));
    if (!(iabs > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->header_line,
                            "i_A is 0 in every row: Kf(x) needs a current");
    for (int j = 0; j < n; j++)
        if (fabs(w[j]) < 1e-3 * iabs)
            return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, j),
                                "i_A = %g A, too small to divide the force by", w[j]);
    k->offset = k->imax - k->imin > 0.1 * iabs;
    k->xm = 0.5 * (k->xmin + k->xmax);
    k->half = 0.5 * (k->xmax - k->xmin);
    for (int j = 0; j < n; j++)
        k->u[j] = (x[j] - k->xm) / k->half;
    return VC_OK;
}

/* Highest order tried: as asked, within the rows and the distinct positions. */
static int kfx_order_max(const vc_fit_options *o, const kfx_work *k, int n, double *tmp)
{
    int omax = o->kfx_max_order < VC_FIT_MAX_ORDER ? o->kfx_max_order : VC_FIT_MAX_ORDER;
    if (omax > n - 4 - k->offset)
        omax = n - 4 - k->offset;
    /* a polynomial through k distinct positions has at most k - 1 useful orders */
    int nd = fit_distinct(k->x, n, tmp);
    if (omax > nd - 2)
        omax = nd - 2;
    if (omax < 0)
        omax = 0;
    return omax;
}

enum { KFX_GRID = 4001 };

/* Centre, Kf there and the losses at both stroke ends with delta-method intervals,
 * F0 and the polynomial in x. */
static void kfx_params(const vc_fit_options *o, const kfx_work *k, vc_fit_result *r)
{
    const linfit *lf = &k->lf;
    int order = k->order, p = k->p;
    double uc = k->uc, pc = k->pc, tq = fit_tq(o->confidence, lf->dof);
    double gc[FIT_MAXP], g[FIT_MAXP];
    for (int q = 0; q <= order; q++)
        gc[q] = pow(uc, q);
    fit_add_param(r, "Kf_center", "N_per_A", pc, sqrt(quad(lf->cov, p, 0, gc, order + 1)), tq);
    static const char *const loss_name[2] = {"loss_x_min", "loss_x_max"};
    for (int side = 0; side < 2; side++) {
        double ue = side ? 1.0 : -1.0, pe = poly(lf->coef, order, ue);
        for (int q = 0; q <= order; q++)
            g[q] = -(pow(ue, q) * pc - pe * gc[q]) / (pc * pc);
        fit_add_param(r, loss_name[side], "", 1.0 - pe / pc,
                      sqrt(quad(lf->cov, p, 0, g, order + 1)), tq);
    }
    if (k->offset)
        fit_add_param(r, "F0", "N", lf->coef[order + 1], sqrt(lf->cov[(p - 1) * p + p - 1]), tq);
    r->kfx.order = order;
    r->kfx.order_max = k->omax;
    r->kfx.offset_fitted = k->offset;
    r->kfx.x_mid = k->xm;
    for (int q = 0; q <= order; q++)
        r->kfx.coef[q] = lf->coef[q] / pow(k->half, q);
    r->kfx.x_min = k->xmin;
    r->kfx.x_max = k->xmax;
    r->kfx.x_center = k->xm + uc * k->half;
    r->kfx.i_mean_A = k->imean;
    r->kfx.limit = o->kfx_limit;
}

/* Stroke limit on each side of the centre: where Kf first falls below limit x centre
 * (linear between grid points), or not found within the measured stroke. */
static void kfx_stroke_limits(const vc_fit_options *o, const kfx_work *k, vc_fit_result *r)
{
    double target = o->kfx_limit * k->pc;
    for (int side = 0; side < 2; side++) {
        double step = (side ? 2.0 : -2.0) / (KFX_GRID - 1.0), up = k->uc, pp = k->pc;
        int found = 0;
        for (int g2 = 0; g2 < KFX_GRID; g2++) {
            double un = up + step;
            if (un < -1.0 - 1e-12 || un > 1.0 + 1e-12)
                break;
            double pn = poly(k->lf.coef, k->order, un);
            if (pn < target) {
                double frac = (pp - target) / (pp - pn);
                double ul = up + frac * step;
                if (side)
                    r->kfx.x_limit_hi = k->xm + ul * k->half;
                else
                    r->kfx.x_limit_lo = k->xm + ul * k->half;
                found = 1;
                break;
            }
            up = un;
            pp = pn;
        }
        if (side)
            r->kfx.limit_hi_found = found;
        else
            r->kfx.limit_lo_found = found;
    }
}

/* Order by BIC, the centre (maximum of the polynomial on a fine grid of the measured
 * stroke), which must be positive. */
static vc_status kfx_solve(const vc_fit_data *d, const vc_fit_options *o, kfx_work *k,
                           int *used, double *X, vc_fit_result *r, vc_error *err)
{
    int n = d->n;
    k->omax = kfx_order_max(o, k, n, X);
    for (int q = 0; q <= VC_FIT_MAX_ORDER; q++)
        r->kfx.bic[q] = (double)NAN;
    vc_status st = fit_poly_bic(k->u, k->w, k->F, n, 0, k->omax, k->offset, o->robust, o, used,
                                r->kfx.bic, &k->order, &k->lf, X, err);
    if (st != VC_OK)
        return st;
    k->p = k->order + 1 + k->offset;
    k->uc = -1.0;
    k->pc = -HUGE_VAL;
    for (int g = 0; g < KFX_GRID; g++) {
        double ug = -1.0 + 2.0 * g / (KFX_GRID - 1.0), pg = poly(k->lf.coef, k->order, ug);
        if (pg > k->pc) {
            k->pc = pg;
            k->uc = ug;
        }
    }
    if (!(k->pc > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->header_line,
                            "Kf(x) is not positive anywhere (check the sign of i_A and F_N)");
    return VC_OK;
}

vc_status fit_kfx(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                  vc_error *err)
{
    int n = d->n;
    if (n < 8)
        return vc_error_set(err, VC_ERR_INPUT, d->file,
                            n > 0 ? fit_line(d, n - 1) : d->header_line,
                            "%d data rows, too few for Kf(x) (at least 8)", n);
    double *buf = malloc(sizeof(double) * (size_t)n * 4);
    double *X = malloc(sizeof(double) * (size_t)n * (VC_FIT_MAX_ORDER + 2));
    int *used = malloc(sizeof(int) * (size_t)n);
    vc_fit_result *r = fit_result_new(VC_FIT_KFX, n, 0);
    vc_status st = VC_OK;
    if (!buf || !X || !used || !r) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto cleanup;
    }
    kfx_work k = {.x = buf, .u = buf + n, .w = buf + 2 * n, .F = buf + 3 * n};
    if ((st = kfx_load(d, &k, err)) != VC_OK || (st = kfx_solve(d, o, &k, used, X, r, err)) != VC_OK)
        goto cleanup;
    kfx_params(o, &k, r);
    kfx_stroke_limits(o, &k, r);
    double f0 = k.offset ? k.lf.coef[k.order + 1] : 0.0;
    for (int j = 0; j < n; j++) {
        r->x[j] = k.x[j];
        r->y[j] = (k.F[j] - f0) / k.w[j];
        r->yfit[j] = poly(k.lf.coef, k.order, k.u[j]);
    }
    if ((st = fit_finish(r, d, &k.lf, used, err)) != VC_OK)
        goto cleanup;
    snprintf(r->resid_unit, sizeof r->resid_unit, "N");
    r->xlabel = "position x (m)";
    r->ylabel = "Kf = (F - F0)/i (N/A)";
    *out = r;
    r = NULL;
cleanup:
    vc_fit_result_free(&r);
    free(used);
    free(X);
    free(buf);
    return st;
}

double vc_fit_kfx_eval(const vc_fit_result *r, double x_m)
{
    if (!r || r->kind != VC_FIT_KFX)
        return (double)NAN;
    return poly(r->kfx.coef, r->kfx.order, x_m - r->kfx.x_mid);
}

static double binom(int n, int k)
{
    double b = 1.0;
    for (int i = 1; i <= k; i++)
        b = b * (n - k + i) / i;
    return b;
}

/* Working state of one Hall calibration. */
typedef struct {
    double *x, *s, *u; /* reference position, s = Uf^2 - Ur^2, scaled s (n each) */
    double k, x0;      /* linear map */
    double sm, sh;     /* centre and half range of s over the used rows */
    int omin, omax, order;
    linfit lf, lh; /* linear map, higher-order map */
} hall_work;

/* x and s from the columns, both must vary; the linear map x = k s + x0 with outlier
 * detection, its parameters, and the largest deviation in % of the measured range. */
static vc_status hall_linear(const vc_fit_data *d, const vc_fit_options *o, hall_work *h,
                             double *X, int *used, vc_fit_result *r, vc_error *err)
{
    int n = d->n;
    double *x = h->x, *s = h->s;
    for (int j = 0; j < n; j++) {
        double uf = fit_at(d, 1, j), ur = fit_at(d, 2, j);
        x[j] = fit_at(d, 0, j);
        s[j] = uf * uf - ur * ur;
    }
    vc_status st;
    if ((st = check_var(x, n, "x_m", d, "the calibration needs several positions", err)) != VC_OK ||
        (st = check_var(s, n, "U_front_V^2 - U_rear_V^2", d,
                        "the sensors do not see the motion", err)) != VC_OK)
        return st;
    for (int j = 0; j < n; j++) {
        X[2 * j] = s[j];
        X[2 * j + 1] = 1.0;
        used[j] = 1;
    }
    linfit *lf = &h->lf;
    if ((st = fit_linear(X, x, n, 2, o->robust, o, used, lf, err)) != VC_OK)
        return st;
    double tq = fit_tq(o->confidence, lf->dof);
    h->k = lf->coef[0];
    h->x0 = lf->coef[1];
    fit_add_param(r, "k", "m_per_V2", h->k, sqrt(lf->cov[0]), tq);
    fit_add_param(r, "x0", "m", h->x0, sqrt(lf->cov[3]), tq);
    if ((st = fit_finish(r, d, lf, used, err)) != VC_OK)
        return st;
    double xlo = HUGE_VAL, xhi = -HUGE_VAL, slo = HUGE_VAL, shi = -HUGE_VAL, dev = 0.0;
    for (int j = 0; j < n; j++) {
        if (!used[j])
            continue;
        xlo = fmin(xlo, x[j]);
        xhi = fmax(xhi, x[j]);
        slo = fmin(slo, s[j]);
        shi = fmax(shi, s[j]);
        dev = fmax(dev, fabs(x[j] - (h->k * s[j] + h->x0)));
    }
    r->hall.range_m = xhi - xlo;
    r->hall.max_dev_pct = 100.0 * dev / r->hall.range_m;
    h->sm = 0.5 * (slo + shi);
    h->sh = 0.5 * (shi - slo);
    return VC_OK;
}

/* Orders tried for the higher-order map: as asked or 2..5, within the used rows and
 * the distinct values of s. */
static void hall_orders(const vc_fit_options *o, hall_work *h, int n, double *tmp)
{
    int m = h->lf.n_used;
    int omax = o->hall_order > 0 ? o->hall_order : 5;
    int omin = o->hall_order > 0 ? o->hall_order : 2;
    if (omax > VC_FIT_MAX_ORDER)
        omax = VC_FIT_MAX_ORDER;
    if (omax > m - 4)
        omax = m - 4;
    int nd = fit_distinct(h->s, n, tmp);
    if (omax > nd - 2)
        omax = nd - 2;
    if (omin > omax)
        omin = omax;
    h->omin = omin;
    h->omax = omax;
}

/* Higher-order map on the linear map's used rows, in u = (s - sm)/sh, order by BIC.
 * fit_poly_bic resets its used array: it gets the used rows copied, so the linear
 * map's outliers stay out. */
static vc_status hall_poly(const vc_fit_data *d, const vc_fit_options *o, hall_work *h,
                           const int *used, double *X, vc_error *err)
{
    int n = d->n, m = h->lf.n_used;
    for (int j = 0; j < n; j++)
        h->u[j] = (h->s[j] - h->sm) / h->sh;
    double bic[VC_FIT_MAX_ORDER + 1];
    h->order = h->omin;
    int *used2 = malloc(sizeof(int) * (size_t)n);
    double *xs = malloc(sizeof(double) * (size_t)m), *us = malloc(sizeof(double) * (size_t)m);
    double *os = malloc(sizeof(double) * (size_t)m);
    vc_status st;
    if (!used2 || !xs || !us || !os) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto done;
    }
    for (int j = 0, q = 0; j < n; j++)
        if (used[j]) {
            xs[q] = h->x[j];
            us[q] = h->u[j];
            os[q] = 1.0;
            q++;
        }
    st = fit_poly_bic(us, os, xs, m, h->omin, h->omax, 0, 0, o, used2, bic, &h->order, &h->lh, X,
                      err);
done:
    free(xs);
    free(us);
    free(os);
    free(used2);
    return st;
}

/* The map in powers of s (binomial expansion of u^q) and the plotted series. */
static void hall_fill(const hall_work *h, int n, const int *used, vc_fit_result *r)
{
    int order = h->order;
    double sm = h->sm, sh = h->sh;
    r->hall.order = order;
    for (int q = 0; q <= VC_FIT_MAX_ORDER; q++)
        r->hall.coef[q] = 0.0;
    for (int q = 0; q <= order; q++) {
        double aq = h->lh.coef[q] / pow(sh, q);
        for (int i = 0; i <= q; i++)
            r->hall.coef[i] += aq * binom(q, i) * pow(-sm, q - i);
    }
    double dev2 = 0.0;
    for (int j = 0; j < n; j++) {
        r->x[j] = h->s[j];
        r->y[j] = h->x[j];
        r->yfit[j] = h->k * h->s[j] + h->x0;
        r->yfit2[j] = poly(h->lh.coef, order, h->u[j]);
        if (used[j])
            dev2 = fmax(dev2, fabs(h->x[j] - r->yfit2[j]));
    }
    r->hall.max_dev_hi_pct = 100.0 * dev2 / r->hall.range_m;
    snprintf(r->resid_unit, sizeof r->resid_unit, "m");
    r->xlabel = "s = Ufront^2 - Urear^2 (V^2)";
    r->ylabel = "reference position x (m)";
}

vc_status fit_hall(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                   vc_error *err)
{
    int n = d->n;
    if (n < 8)
        return vc_error_set(err, VC_ERR_INPUT, d->file,
                            n > 0 ? fit_line(d, n - 1) : d->header_line,
                            "%d data rows, too few for the Hall calibration (at least 8)", n);
    double *buf = malloc(sizeof(double) * (size_t)n * 3);
    double *X = malloc(sizeof(double) * (size_t)n * (VC_FIT_MAX_ORDER + 2));
    int *used = malloc(sizeof(int) * (size_t)n);
    vc_fit_result *r = fit_result_new(VC_FIT_HALL, n, 1);
    vc_status st = VC_OK;
    if (!buf || !X || !used || !r) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto cleanup;
    }
    hall_work h = {.x = buf, .s = buf + n, .u = buf + 2 * n};
    if ((st = hall_linear(d, o, &h, X, used, r, err)) != VC_OK)
        goto cleanup;
    hall_orders(o, &h, n, X);
    if ((st = hall_poly(d, o, &h, used, X, err)) != VC_OK)
        goto cleanup;
    hall_fill(&h, n, used, r);
    *out = r;
    r = NULL;
cleanup:
    vc_fit_result_free(&r);
    free(used);
    free(X);
    free(buf);
    return st;
}
