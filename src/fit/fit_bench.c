/* fit_bench.c - static fits: Kf from force-current pairs, R from DC voltage-current
 * pairs, and L (with R) from the current step of a blocked coil (paper 3.1, Table 2).
 *
 * kf: F = Kf i + F0 (eq. 5 plus an offset: coil weight, friction), r: V = R i + V0
 * (Ohm's law plus an amplifier offset), both by the robust linear engine of
 * fit_core.c. With a T_degC column, r fits V = R_ref (1 + alpha (T - T_ref)) i + V0
 * (linear temperature law of copper resistance, IEC 60028), so R_ref is the
 * resistance at 20 degC, and R is reported at the mean measured temperature.
 *
 * l: the coil is blocked (v = 0), so eq. 4 reduces to L di/dt = V - R i; for a
 * voltage step V_s at t0 from zero current, i(t) = (V_s/R)(1 - exp(-(t - t0) R/L)).
 * R, L and t0 are fitted to the samples after the step edge by nonlinear least
 * squares (gsl_multifit_nlinear, Levenberg-Marquardt with geodesic acceleration off,
 * analytic Jacobian, scaled parameters); V_s is the mean measured voltage over the
 * same samples. Covariance: s^2 (J'J)^-1 at the solution plus the first-order
 * contribution of V_s's standard error (R and L both scale with V_s for a given
 * current record). */
#include "fit/fit_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

/* A column that does not vary cannot excite its term. */
static vc_status check_excited(const vc_fit_data *d, int k, const char *name, const char *what,
                               vc_error *err)
{
    double lo, hi, mean;
    fit_range(d, k, &lo, &hi, &mean);
    double scale = fmax(fabs(lo), fabs(hi));
    if (!(hi - lo > 1e-9 * scale) || hi == lo)
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->header_line,
                            "%s is constant (%g in every row): %s", name, lo, what);
    return VC_OK;
}

static vc_status check_points(const vc_fit_data *d, int need, vc_error *err)
{
    if (d->n < need)
        return vc_error_set(err, VC_ERR_INPUT, d->file, d->n > 0 ? fit_line(d, d->n - 1) : d->header_line,
                            "%d data rows, too few for this fit (at least %d)", d->n, need);
    return VC_OK;
}

vc_status fit_kf_r(vc_fit_kind k, const vc_fit_data *d, const vc_fit_options *o,
                   vc_fit_result **out, vc_error *err)
{
    vc_status st;
    if ((st = check_points(d, 5, err)) != VC_OK)
        return st;
    if ((st = check_excited(d, 0, "i_A",
                            "a slope needs at least two distinct currents", err)) != VC_OK)
        return st;
    int n = d->n;
    double *X = malloc(sizeof(double) * 2 * (size_t)n), *y = malloc(sizeof(double) * (size_t)n);
    int *used = malloc(sizeof(int) * (size_t)n);
    vc_fit_result *r = fit_result_new(k, n, 0);
    if (!X || !y || !used || !r) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto cleanup;
    }
    int with_t = k == VC_FIT_R && d->temp;
    double tmean = 0.0;
    for (int j = 0; j < n; j++) {
        double i = fit_at(d, 0, j);
        double f = with_t ? 1.0 + o->alpha_per_K * (d->temp[j] - o->t_ref_K) : 1.0;
        X[2 * j] = i * f;
        X[2 * j + 1] = 1.0;
        y[j] = fit_at(d, 1, j);
        used[j] = 1;
        if (with_t)
            tmean += d->temp[j];
    }
    linfit lf;
    if ((st = fit_linear(X, y, n, 2, o->robust, o, used, &lf, err)) != VC_OK)
        goto cleanup;
    double tq = fit_tq(o->confidence, lf.dof);
    double se0 = sqrt(lf.cov[0]), se1 = sqrt(lf.cov[3]);
    if (k == VC_FIT_KF) {
        fit_add_param(r, "Kf", "N_per_A", lf.coef[0], se0, tq);
        fit_add_param(r, "F0", "N", lf.coef[1], se1, tq);
        snprintf(r->resid_unit, sizeof r->resid_unit, "N");
        r->xlabel = "current i (A)";
        r->ylabel = "force F (N)";
    } else {
        if (with_t) {
            tmean /= n;
            double f = 1.0 + o->alpha_per_K * (tmean - o->t_ref_K);
            fit_add_param(r, "R", "ohm", lf.coef[0] * f, se0 * f, tq);
            fit_add_param(r, "R_20degC", "ohm", lf.coef[0], se0, tq);
            r->r.have_temp = 1;
            r->r.t_mean_K = tmean;
        } else {
            fit_add_param(r, "R", "ohm", lf.coef[0], se0, tq);
        }
        fit_add_param(r, "V0", "V", lf.coef[1], se1, tq);
        snprintf(r->resid_unit, sizeof r->resid_unit, "V");
        r->xlabel = "current i (A)";
        r->ylabel = "voltage V (V)";
    }
    for (int j = 0; j < n; j++) {
        r->x[j] = fit_at(d, 0, j);
        r->y[j] = y[j];
        r->yfit[j] = lf.coef[0] * X[2 * j] + lf.coef[1];
    }
    if ((st = fit_finish(r, d, &lf, used, err)) != VC_OK)
        goto cleanup;
    *out = r;
    r = NULL;
cleanup:
    vc_fit_result_free(&r);
    free(used);
    free(y);
    free(X);
    return st;
}

/* ---- L from a current step ---- */

typedef struct {
    const double *t, *i; /* fitted samples */
    int m;
    double vs, r0, l0, t00, tau0; /* scales: p = (R/r0, L/l0, (t0 - t00)/tau0) */
} step_data;

static void step_unscale(const step_data *s, const gsl_vector *p, double *R, double *L, double *t0)
{
    *R = gsl_vector_get(p, 0) * s->r0;
    *L = gsl_vector_get(p, 1) * s->l0;
    *t0 = s->t00 + gsl_vector_get(p, 2) * s->tau0;
}

static int step_f(const gsl_vector *p, void *user, gsl_vector *f)
{
    const step_data *s = user;
    double R, L, t0;
    step_unscale(s, p, &R, &L, &t0);
    for (int j = 0; j < s->m; j++) {
        double u = s->t[j] - t0;
        gsl_vector_set(f, (size_t)j, s->vs / R * (1.0 - exp(-u * R / L)) - s->i[j]);
    }
    return GSL_SUCCESS;
}

/* d/dR = -(Vs/R^2)(1 - E) + (Vs/R) E u/L, d/dL = -(Vs/L^2) E u, d/dt0 = -(Vs/L) E,
 * with E = exp(-u R/L), then times the parameter scales. */
static int step_df(const gsl_vector *p, void *user, gsl_matrix *J)
{
    const step_data *s = user;
    double R, L, t0;
    step_unscale(s, p, &R, &L, &t0);
    for (int j = 0; j < s->m; j++) {
        double u = s->t[j] - t0, E = exp(-u * R / L);
        double dR = -s->vs / (R * R) * (1.0 - E) + s->vs / R * E * u / L;
        double dL = -s->vs / (L * L) * E * u;
        double dt = -s->vs / L * E;
        gsl_matrix_set(J, (size_t)j, 0, dR * s->r0);
        gsl_matrix_set(J, (size_t)j, 1, dL * s->l0);
        gsl_matrix_set(J, (size_t)j, 2, dt * s->tau0);
    }
    return GSL_SUCCESS;
}

/* Time increasing and a voltage step: *edge is the first sample past half-way from the
 * first voltage to the farthest one. The model starts from zero current: the record
 * must hold the level before the step, and the step must stand well clear of the
 * voltage noise. */
static vc_status step_find_edge(const vc_fit_data *d, int *edge_out, vc_error *err)
{
    vc_status st;
    if ((st = check_points(d, 20, err)) != VC_OK)
        return st;
    int n = d->n;
    for (int j = 1; j < n; j++)
        if (!(fit_at(d, 0, j) > fit_at(d, 0, j - 1)))
            return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, j),
                                "t_s does not increase (%.17g after %.17g)", fit_at(d, 0, j),
                                fit_at(d, 0, j - 1));
    if ((st = check_excited(d, 1, "V_V", "a step fit needs a voltage step", err)) != VC_OK)
        return st;
    double v_first = fit_at(d, 1, 0), v_far = v_first;
    for (int j = 0; j < n; j++)
        if (fabs(fit_at(d, 1, j) - v_first) > fabs(v_far - v_first))
            v_far = fit_at(d, 1, j);
    double half = v_first + 0.5 * (v_far - v_first), sgn = v_far > v_first ? 1.0 : -1.0;
    int edge = 0;
    while (edge < n && sgn * (fit_at(d, 1, edge) - half) <= 0.0)
        edge++;
    *edge_out = edge;
    if (edge < 3)
        return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, edge < n ? edge : n - 1),
                            "%d samples before the voltage step (at least 3: record the step "
                            "from zero current with pre-trigger samples)",
                            edge);
    double post = 0.0, post2 = 0.0;
    int np = 0;
    for (int j = edge + 1; j < n; j++, np++) {
        post += fit_at(d, 1, j);
        post2 += fit_at(d, 1, j) * fit_at(d, 1, j);
    }
    double pre = 0.0;
    for (int j = 0; j < edge; j++)
        pre += fit_at(d, 1, j);
    pre /= edge;
    if (np > 1) {
        post /= np;
        double sd = sqrt(fmax(post2 / np - post * post, 0.0));
        if (!(fabs(post - pre) > 10.0 * sd))
            return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, edge),
                                "no clear voltage step in V_V (%.4g V to %.4g V with "
                                "%.3g V noise)",
                                pre, post, sd);
    }
    int m = n - edge - 1;
    if (m < 10)
        return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, edge < n ? edge : n - 1),
                            "only %d samples after the voltage step (at least 10)", m < 0 ? 0 : m);
    return VC_OK;
}

/* The samples after the step into sd->t, sd->i (m each, caller's arrays), the step
 * voltage and the variance of its mean, and the scales of the start point: R from
 * the final current, tau from the 63 % point. */
static vc_status step_setup(const vc_fit_data *d, int edge, double *t, double *i, step_data *sd,
                            double *var_vs, vc_error *err)
{
    int n = d->n, first = edge + 1, m = n - first;
    double vs = 0.0, vs2 = 0.0;
    for (int j = 0; j < m; j++) {
        t[j] = fit_at(d, 0, first + j);
        i[j] = fit_at(d, 2, first + j);
        double v = fit_at(d, 1, first + j);
        vs += v;
        vs2 += v * v;
    }
    vs /= m;
    *var_vs = fmax(vs2 / m - vs * vs, 0.0) * m / (m - 1.0) / m;
    int tail = m / 10 > 3 ? m / 10 : 3;
    double iss = 0.0;
    for (int j = m - tail; j < m; j++)
        iss += i[j];
    iss /= tail;
    if (!(fabs(iss) > 0.0) || iss * vs <= 0.0)
        return vc_error_set(err, VC_ERR_INPUT, d->file, fit_line(d, n - 1),
                            "i_A does not follow the voltage step (final current %g A for %g V)",
                            iss, vs);
    *sd = (step_data){.t = t, .i = i, .m = m, .vs = vs};
    sd->r0 = vs / iss;
    sd->t00 = 0.5 * (fit_at(d, 0, edge) + fit_at(d, 0, edge > 0 ? edge - 1 : 0));
    int k63 = 0;
    while (k63 < m - 1 && fabs(i[k63]) < 0.632 * fabs(iss))
        k63++;
    sd->tau0 = fmax(t[k63] - sd->t00, t[1] - t[0]);
    sd->l0 = sd->r0 * sd->tau0;
    return VC_OK;
}

/* Trust-region least squares from the scaled start (1, 1, 0); the unscaled covariance
 * factor in cov (times s^2 later), the residual sum of squares and the iterations. */
static vc_status step_solve(const vc_fit_data *d, const vc_fit_options *o, step_data *sd,
                            gsl_multifit_nlinear_workspace *w, gsl_vector *p0, gsl_matrix *cov,
                            double *ssr_out, int *iters_out, vc_error *err)
{
    int m = sd->m;
    gsl_vector_set(p0, 0, 1.0);
    gsl_vector_set(p0, 1, 1.0);
    gsl_vector_set(p0, 2, 0.0);
    gsl_multifit_nlinear_fdf fdf = {.f = step_f, .df = step_df, .fvv = NULL, .n = (size_t)m,
                                    .p = 3, .params = sd};
    int info = 0;
    int rc = gsl_multifit_nlinear_init(p0, &fdf, w);
    if (rc == GSL_SUCCESS)
        rc = gsl_multifit_nlinear_driver((size_t)o->max_iter, 1e-12, 1e-12, 1e-14, NULL, NULL,
                                         &info, w);
    gsl_vector *f = gsl_multifit_nlinear_residual(w);
    double ssr = 0.0;
    gsl_blas_ddot(f, f, &ssr);
    int iters = (int)gsl_multifit_nlinear_niter(w);
    if (rc == GSL_SUCCESS)
        rc = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, cov);
    *ssr_out = ssr;
    *iters_out = iters;
    if (rc != GSL_SUCCESS)
        return vc_error_set(err, VC_ERR_NUMERIC, d->file, 0,
                            "step fit did not converge after %d of %d iterations (%s), residual "
                            "RMS %.3g A",
                            iters, o->max_iter, gsl_strerror(rc), sqrt(ssr / m));
    return VC_OK;
}

/* Parameters with intervals (the fit's and V_s's own error), figures and series. */
static vc_status step_fill(const vc_fit_data *d, const vc_fit_options *o, const step_data *sd,
                           const gsl_vector *x, const gsl_matrix *cov, double ssr, int iters,
                           double var_vs, vc_fit_result *r, vc_error *err)
{
    int n = d->n, m = sd->m, first = n - m;
    double vs = sd->vs;
    double R, L, t0;
    step_unscale(sd, x, &R, &L, &t0);
    if (!(R > 0.0) || !(L > 0.0))
        return vc_error_set(err, VC_ERR_NUMERIC, d->file, 0,
                            "step fit ended at R = %g ohm, L = %g H (not physical)", R, L);
    double dof = m - 3.0, s2 = ssr / dof, tq = fit_tq(o->confidence, dof);
    double sc[3] = {sd->r0, sd->l0, sd->tau0};
    double c[9];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            c[a * 3 + b] = s2 * gsl_matrix_get(cov, (size_t)a, (size_t)b) * sc[a] * sc[b];
    /* V_s's own error: dR/dVs = R/Vs, dL/dVs = L/Vs. */
    double rel = var_vs / (vs * vs);
    c[0] += R * R * rel;
    c[4] += L * L * rel;
    fit_add_param(r, "L", "H", L, sqrt(c[4]), tq);
    fit_add_param(r, "R", "ohm", R, sqrt(c[0]), tq);
    fit_add_param(r, "t0", "s", t0, sqrt(c[8]), tq);
    r->l.v_step_V = vs;
    r->l.tau_s = L / R;
    r->l.iterations = iters;
    double imean = 0.0, sst = 0.0;
    for (int j = 0; j < m; j++)
        imean += sd->i[j];
    imean /= m;
    for (int j = 0; j < m; j++)
        sst += (sd->i[j] - imean) * (sd->i[j] - imean);
    linfit lf = {.n_used = m, .ssr = ssr, .sst = sst, .dof = dof};
    lf.r2 = sst > 0.0 ? 1.0 - ssr / sst : 1.0;
    int *used = r->used;
    for (int j = 0; j < n; j++) {
        double tj = fit_at(d, 0, j);
        r->x[j] = tj;
        r->y[j] = fit_at(d, 2, j);
        r->yfit[j] = tj > t0 ? vs / R * (1.0 - exp(-(tj - t0) * R / L)) : 0.0;
        used[j] = 1;
    }
    vc_status st = fit_finish(r, d, &lf, used, err);
    if (st != VC_OK)
        return st;
    /* the samples before the step are data, not fitted: shown, not counted */
    for (int j = 0; j < first; j++)
        used[j] = 0;
    r->n_outliers = 0;
    snprintf(r->resid_unit, sizeof r->resid_unit, "A");
    r->xlabel = "time t (s)";
    r->ylabel = "current i (A)";
    return VC_OK;
}

vc_status fit_step_l(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                     vc_error *err)
{
    int edge = 0;
    vc_status st = step_find_edge(d, &edge, err);
    if (st != VC_OK)
        return st;
    int n = d->n, m = n - edge - 1;
    double *t = malloc(sizeof(double) * (size_t)m), *i = malloc(sizeof(double) * (size_t)m);
    vc_fit_result *r = fit_result_new(VC_FIT_L, n, 0);
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_matrix *cov = NULL;
    gsl_vector *p0 = gsl_vector_alloc(3);
    if (!t || !i || !r || !p0) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto cleanup;
    }
    step_data sd;
    double var_vs = 0.0, ssr = 0.0;
    int iters = 0;
    if ((st = step_setup(d, edge, t, i, &sd, &var_vs, err)) != VC_OK)
        goto cleanup;
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, (size_t)m, 3);
    cov = gsl_matrix_alloc(3, 3);
    if (!w || !cov) {
        st = vc_error_set(err, VC_ERR_NOMEM, d->file, 0, "out of memory");
        goto cleanup;
    }
    if ((st = step_solve(d, o, &sd, w, p0, cov, &ssr, &iters, err)) != VC_OK ||
        (st = step_fill(d, o, &sd, w->x, cov, ssr, iters, var_vs, r, err)) != VC_OK)
        goto cleanup;
    *out = r;
    r = NULL;
cleanup:
    gsl_vector_free(p0);
    gsl_matrix_free(cov);
    gsl_multifit_nlinear_free(w);
    vc_fit_result_free(&r);
    free(i);
    free(t);
    return st;
}
