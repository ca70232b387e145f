/* profile.c - the uniform-grid profile: construction, validation, resampling, summary. */
#include "profiles/profiles.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"

/* Invariants of a vc_profile: n >= 2, dt_s > 0, all five arrays of n finite values,
 * t_s[i] = t_s[0] + i dt_s: computed so when resampled; kept as read when the input
 * steps already agree to uniform_rtol (dt_s is then their mean). */

void vc_profile_opts_default(vc_profile_opts *o)
{
    o->dt_s = 0.0;
    o->uniform_rtol = 1e-6;
    o->deriv_window_s = 2e-3;
    o->deriv_window = 0;
    o->deriv_degree = VC_LRF_PARABOLA;
}

void vc_profile_free(vc_profile **p)
{
    if (!p || !*p)
        return;
    vc_profile *q = *p;
    free(q->t_s);
    free(q->x_m);
    free(q->v_m_per_s);
    free(q->a_m_per_s2);
    free(q->F_N);
    free(q);
    *p = NULL;
}

vc_status vc_profile_new(int n, double t0_s, double dt_s, vc_profile **out, vc_error *err)
{
    *out = NULL;
    if (n < 2 || n > VC_PROFILE_MAX_SAMPLES)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%d profile samples (expected 2 to %d)",
                            n, VC_PROFILE_MAX_SAMPLES);
    if (!(dt_s > 0.0) || !isfinite(dt_s) || !isfinite(t0_s))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "profile step %g s (expected > 0)",
                            dt_s);
    vc_profile *p = calloc(1, sizeof *p);
    if (!p)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for a profile");
    size_t sz = (size_t)n * sizeof(double);
    p->t_s = calloc(1, sz);
    p->x_m = calloc(1, sz);
    p->v_m_per_s = calloc(1, sz);
    p->a_m_per_s2 = calloc(1, sz);
    p->F_N = calloc(1, sz);
    if (!p->t_s || !p->x_m || !p->v_m_per_s || !p->a_m_per_s2 || !p->F_N) {
        vc_profile_free(&p);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for %d samples", n);
    }
    p->n = n;
    p->dt_s = dt_s;
    p->src_n = n;
    for (int i = 0; i < n; i++)
        p->t_s[i] = t0_s + i * dt_s;
    *out = p;
    return VC_OK;
}

vc_status vc_profile_resample(const double *t, const double *y, int n, const double *tq,
                              int m, double *yq, vc_error *err)
{
    if (n < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "resampling needs 2 points, got %d", n);
    const gsl_interp_type *type = n >= 3 ? gsl_interp_steffen : gsl_interp_linear;
    gsl_interp *in = gsl_interp_alloc(type, (size_t)n);
    gsl_interp_accel *acc = gsl_interp_accel_alloc();
    vc_status st = VC_OK;
    if (!in || !acc) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the interpolant");
        goto cleanup;
    }
    int rc = gsl_interp_init(in, t, y, (size_t)n);
    for (int i = 0; rc == GSL_SUCCESS && i < m; i++) {
        double tt = tq[i];
        if (tt < t[0])
            tt = t[0];
        if (tt > t[n - 1])
            tt = t[n - 1];
        rc = gsl_interp_eval_e(in, t, y, tt, acc, &yq[i]);
    }
    if (rc != GSL_SUCCESS)
        st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "interpolation failed: %s",
                          gsl_strerror(rc));
cleanup:
    gsl_interp_accel_free(acc);
    gsl_interp_free(in);
    return st;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int src_line(const int *line, int i)
{
    return line ? line[i] : 0;
}

/* Validate raw samples: count, finiteness, strictly increasing time. */
static vc_status check_samples(const double *t, const double *const *cols, const char *const *names,
                               int n_cols, int n, const char *name, const int *line,
                               vc_error *err)
{
    if (n < VC_PROFILE_MIN_SAMPLES)
        return vc_error_set(err, VC_ERR_INPUT, name, 0,
                            "%d samples (expected at least %d)", n, VC_PROFILE_MIN_SAMPLES);
    if (n > VC_PROFILE_MAX_SAMPLES)
        return vc_error_set(err, VC_ERR_INPUT, name, 0, "%d samples (at most %d)", n,
                            VC_PROFILE_MAX_SAMPLES);
    for (int i = 0; i < n; i++) {
        if (!isfinite(t[i]))
            return vc_error_set(err, VC_ERR_INPUT, name, src_line(line, i),
                                "t_s is not finite (expected a number)");
        for (int c = 0; c < n_cols; c++)
            if (cols[c] && !isfinite(cols[c][i]))
                return vc_error_set(err, VC_ERR_INPUT, name, src_line(line, i),
                                    "%s is not finite (expected a number)", names[c]);
        if (i > 0 && !(t[i] > t[i - 1]))
            return vc_error_set(err, VC_ERR_INPUT, name, src_line(line, i),
                                "t_s = %.17g does not increase (previous %.17g)", t[i], t[i - 1]);
    }
    return VC_OK;
}

vc_status vc_profile_from_samples(const double *t, const double *x, const double *v,
                                  const double *a, const double *F, int n,
                                  const vc_profile_opts *opts, const char *name,
                                  const int *line, vc_profile **out, vc_error *err)
{
    *out = NULL;
    vc_profile_opts def;
    if (!opts) {
        vc_profile_opts_default(&def);
        opts = &def;
    }
    if (!name)
        name = "profile";
    const double *cols[4] = {x, v, a, F};
    const char *const names[4] = {"x_m", "v_m_per_s", "a_m_per_s2", "F_N"};
    if (!t || !x || !F)
        return vc_error_set(err, VC_ERR_INPUT, name, 0, "t_s, x_m and F_N are required");
    vc_status st = check_samples(t, cols, names, 4, n, name, line, err);
    if (st != VC_OK)
        return st;

    /* Median step, and whether the input is already uniform. */
    double *steps = malloc((size_t)(n - 1) * sizeof(double));
    if (!steps)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n - 1; i++)
        steps[i] = t[i + 1] - t[i];
    qsort(steps, (size_t)(n - 1), sizeof(double), cmp_double);
    double med = steps[(n - 1) / 2];
    double smin = steps[0], smax = steps[n - 2];
    free(steps);
    int uniform = (smax - smin) <= opts->uniform_rtol * med;
    double dt = opts->dt_s > 0.0 ? opts->dt_s : med;
    if (opts->dt_s > 0.0 && fabs(opts->dt_s - med) > opts->uniform_rtol * med)
        uniform = 0;
    double span = t[n - 1] - t[0];
    double m_d = floor(span / dt * (1.0 + 1e-12)) + 1.0;
    if (m_d > VC_PROFILE_MAX_SAMPLES)
        return vc_error_set(err, VC_ERR_INPUT, name, 0,
                            "resampling %.6g s at %.6g s gives too many samples", span, dt);
    int m = uniform ? n : (int)m_d;
    if (m < VC_PROFILE_MIN_SAMPLES)
        return vc_error_set(err, VC_ERR_INPUT, name, 0,
                            "resampled profile has %d samples (step %.6g s too coarse)", m, dt);
    vc_profile *p = NULL;
    st = vc_profile_new(m, t[0], uniform ? (span / (n - 1)) : dt, &p, err);
    if (st != VC_OK)
        return st;
    p->src_n = n;
    p->resampled = !uniform;
    double *dst[4] = {p->x_m, p->v_m_per_s, p->a_m_per_s2, p->F_N};
    for (int c = 0; c < 4; c++) {
        if (!cols[c])
            continue;
        if (uniform) {
            memcpy(dst[c], cols[c], (size_t)n * sizeof(double));
        } else {
            st = vc_profile_resample(t, cols[c], n, p->t_s, m, dst[c], err);
            if (st != VC_OK)
                goto fail;
        }
    }
    if (uniform)
        memcpy(p->t_s, t, (size_t)n * sizeof(double));

    if (!v || !a) {
        int w = opts->deriv_window;
        if (w <= 0)
            w = (int)lround(opts->deriv_window_s / p->dt_s);
        if (w % 2 == 0)
            w++;
        if (w < 5)
            w = 5;
        if (w > VC_LRF_MAX_WINDOW)
            w = VC_LRF_MAX_WINDOW % 2 ? VC_LRF_MAX_WINDOW : VC_LRF_MAX_WINDOW - 1;
        if (w > p->n)
            w = p->n % 2 ? p->n : p->n - 1;
        vc_lrf_degree deg = opts->deriv_degree;
        if (deg == VC_LRF_LINE && !a)
            deg = VC_LRF_PARABOLA; /* a line has no second derivative */
        st = vc_lrf_centred(p->x_m, p->n, p->dt_s, w, deg, NULL, v ? NULL : p->v_m_per_s,
                            a ? NULL : p->a_m_per_s2, err);
        if (st != VC_OK) {
            vc_error_prefix(err, "%s: deriving v, a: ", name);
            goto fail;
        }
        p->derived_v = !v;
        p->derived_a = !a;
    }
    *out = p;
    return VC_OK;
fail:
    vc_profile_free(&p);
    return st;
}

void vc_profile_summarize(const vc_profile *p, double m_coil_kg, double g_m_per_s2,
                          vc_profile_summary *s)
{
    memset(s, 0, sizeof *s);
    int n = p->n;
    double dt = p->dt_s;
    s->duration_s = p->t_s[n - 1] - p->t_s[0];
    s->sample_rate_Hz = 1.0 / dt;
    double xmin = p->x_m[0], xmax = p->x_m[0];
    double f2 = 0.0, f1 = 0.0, fa2 = 0.0, fa_prev = 0.0, f2_prev = 0.0, f_prev = 0.0;
    for (int i = 0; i < n; i++) {
        double x = p->x_m[i], F = p->F_N[i];
        double Fa = F - m_coil_kg * (p->a_m_per_s2[i] + g_m_per_s2);
        if (x < xmin)
            xmin = x;
        if (x > xmax)
            xmax = x;
        if (fabs(F) > s->F_peak_N)
            s->F_peak_N = fabs(F);
        if (fabs(Fa) > s->F_act_peak_N)
            s->F_act_peak_N = fabs(Fa);
        if (fabs(p->v_m_per_s[i]) > s->v_peak_m_per_s)
            s->v_peak_m_per_s = fabs(p->v_m_per_s[i]);
        if (fabs(p->a_m_per_s2[i]) > s->a_peak_m_per_s2)
            s->a_peak_m_per_s2 = fabs(p->a_m_per_s2[i]);
        if (i > 0) {
            double rate = fabs(F - f_prev) / dt;
            if (rate > s->dFdt_peak_N_per_s)
                s->dFdt_peak_N_per_s = rate;
            f2 += 0.5 * dt * (F * F + f2_prev);
            f1 += 0.5 * dt * (F + f_prev);
            fa2 += 0.5 * dt * (Fa * Fa + fa_prev);
        }
        f_prev = F;
        f2_prev = F * F;
        fa_prev = Fa * Fa;
    }
    s->stroke_m = xmax - xmin;
    s->x_max_m = xmax;
    s->F_act_sq_integral_N2s = fa2;
    if (s->duration_s > 0.0) {
        s->F_rms_N = sqrt(f2 / s->duration_s);
        s->F_mean_N = f1 / s->duration_s;
        s->F_act_rms_N = sqrt(fa2 / s->duration_s);
    }
}

void vc_profile_travel(const vc_profile *const *p, int n, double *lo_m, double *hi_m)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < n; k++)
        for (int i = 0; i < p[k]->n; i++) {
            lo = fmin(lo, p[k]->x_m[i]);
            hi = fmax(hi, p[k]->x_m[i]);
        }
    if (!(hi >= lo)) /* no profile, or none with a sample: the coil stays at rest */
        lo = hi = 0.0;
    *lo_m = lo;
    *hi_m = hi;
}
