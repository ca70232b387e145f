/* app_fit.c - bench fits of a built actuator (paper 3.1) with their summary, JSON,
 * plot, the .fitted.ini update (its write-back fit/fit_writeback.c) with the device's
 * model values beside the measured ones, and the force / back-EMF Kf comparison. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "core/csv.h"

/* Residuals in the unit a bench user reads (mm of position, mA of current). */
static void resid_display(const char *unit, double *scale, const char **shown)
{
    *scale = 1.0;
    *shown = unit;
    if (strcmp(unit, "m") == 0) {
        *scale = 1e3;
        *shown = "mm";
    } else if (strcmp(unit, "A") == 0) {
        *scale = 1e3;
        *shown = "mA";
    }
}

static const char *model_str(vc_fit_kind k)
{
    switch (k) {
    case VC_FIT_KF: return "F = Kf i + F0";
    case VC_FIT_R: return "V = R i + V0";
    case VC_FIT_L: return "i = (V/R)(1 - exp(-(t - t0) R/L)), blocked coil";
    case VC_FIT_DYNAMIC: return "V = R i + L di/dt + Kf v (eq. 4)";
    case VC_FIT_KFX: return "F = i Kf(x) [+ F0], Kf(x) polynomial";
    case VC_FIT_HALL: return "x = k (U_front^2 - U_rear^2) + x0 (eq. 2)";
    case VC_FIT_KIND_COUNT_: break;
    }
    return "";
}

/* The residual, the points used and the outliers rejected (with their lines). */
static void print_points(FILE *fp, const vc_fit_result *r, int robust)
{
    double rs;
    const char *ru;
    resid_display(r->resid_unit, &rs, &ru);
    fprintf(fp, "  residual RMS %.4g %s, R^2 %.6f, %d of %d points used", r->rms * rs, ru, r->r2,
            r->n_points, r->n_rows);
    if (r->kind == VC_FIT_L || r->kind == VC_FIT_DYNAMIC) {
        /* plain least squares: rows left out are not outliers but outside the model */
        fprintf(fp, ", 0 outliers rejected (least squares, not screened)");
    } else {
        fprintf(fp, ", %d outlier%s rejected", r->n_outliers, r->n_outliers == 1 ? "" : "s");
        if (!robust)
            fprintf(fp, " (--no-robust)");
        for (int i = 0; i < r->n_outliers && i < 10; i++)
            fprintf(fp, "%s%d", i ? ", " : " (lines ", r->outlier_line[i]);
        if (r->n_outliers > 10)
            fprintf(fp, ", ...");
        if (r->n_outliers > 0)
            fprintf(fp, ")");
    }
    fprintf(fp, "\n");
    if (r->kind == VC_FIT_L || r->kind == VC_FIT_DYNAMIC || !r->screened || r->n_outliers == 0)
        return;
    /* why: each one's prediction residual against the limit (fit_core.c) */
    fprintf(fp, "  rejected:");
    for (int i = 0; i < r->n_outliers_shown; i++)
        fprintf(fp, "%s line %d %+.4g %s (%+.3g sd)", i ? "," : "", r->outlier_shown_line[i],
                r->outlier_resid[i] * rs, ru, r->outlier_score[i]);
    if (r->n_outliers > r->n_outliers_shown)
        fprintf(fp, ", ...");
    fprintf(fp, "; limit %.3g sd of the prediction by the other points (Bonferroni: a %g %% "
                "chance that %d good points lose one)\n",
            r->outlier_crit, r->outlier_alpha * 100.0, r->n_rows);
}

/* kfx: the order, the centre and where Kf falls to the limit fraction (measured only). */
static void print_kfx(FILE *fp, const vc_fit_result *r)
{
    fprintf(fp, "  order %d (BIC over 0..%d)%s, current %.4g A, stroke %.4g..%.4g mm\n",
            r->kfx.order, r->kfx.order_max,
            r->kfx.offset_fitted ? ", offset F0 fitted" : ", offset F0 = 0 (one current)",
            r->kfx.i_mean_A, r->kfx.x_min * 1e3, r->kfx.x_max * 1e3);
    fprintf(fp, "  centre (maximum Kf) at x = %.4g mm\n", r->kfx.x_center * 1e3);
    fprintf(fp, "  %.0f %% stroke limit (Kf down to %.0f %% of the centre value):",
            r->kfx.limit * 100.0, r->kfx.limit * 100.0);
    if (!r->kfx.limit_lo_found && !r->kfx.limit_hi_found) {
        fprintf(fp, " not reached within the measured %.4g..%.4g mm (not extrapolated)\n",
                r->kfx.x_min * 1e3, r->kfx.x_max * 1e3);
        return;
    }
    if (r->kfx.limit_lo_found)
        fprintf(fp, " x = %.4g mm and", r->kfx.x_limit_lo * 1e3);
    else
        fprintf(fp, " not reached down to %.4g mm and", r->kfx.x_min * 1e3);
    if (r->kfx.limit_hi_found)
        fprintf(fp, " x = %.4g mm\n", r->kfx.x_limit_hi * 1e3);
    else
        fprintf(fp, " not reached up to %.4g mm (not extrapolated)\n", r->kfx.x_max * 1e3);
}

/* What each kind adds to the parameters: temperature, step, conditioning, shape. */
static void print_kind(FILE *fp, const vc_fit_result *r)
{
    switch (r->kind) {
    case VC_FIT_R:
        if (r->r.have_temp)
            fprintf(fp, "  R is at the mean coil temperature %.4g degC; R_20degC from the "
                        "linear copper law\n",
                    r->r.t_mean_K - 273.15);
        else
            fprintf(fp, "  no T_degC column: the coil is assumed at 20 degC (R is taken as "
                        "R at 20 degC)\n");
        break;
    case VC_FIT_L:
        fprintf(fp, "  step voltage %.5g V, time constant L/R %.5g ms, %d iterations; the %d rows "
                    "before the step are not fitted\n",
                r->l.v_step_V, r->l.tau_s * 1e3, r->l.iterations, r->n_rows - r->n_points);
        break;
    case VC_FIT_DYNAMIC:
        fprintf(fp, "  regression-filter window %d samples (%d rows at the ends not fitted), "
                    "condition number %.3g%s\n",
                r->dyn.window, r->n_rows - r->n_points, r->dyn.cond,
                r->dyn.ill_conditioned ? " (POORLY CONDITIONED: terms not excited independently)"
                                       : "");
        fprintf(fp, "  sensor noise from the record: i %.3g mA, x %.3g um RMS (corrected for); "
                    "residual / noise model %.3g\n",
                r->dyn.sigma_i_A * 1e3, r->dyn.sigma_x_m * 1e6, r->dyn.noise_ratio);
        break;
    case VC_FIT_KFX:
        print_kfx(fp, r);
        break;
    case VC_FIT_HALL:
        fprintf(fp, "  maximum deviation from the linear map %.3g %% of the %.4g mm range\n",
                r->hall.max_dev_pct, r->hall.range_m * 1e3);
        fprintf(fp, "  order-%d map x = sum c_j s^j: maximum deviation %.3g %%; c =", r->hall.order,
                r->hall.max_dev_hi_pct);
        for (int j = 0; j <= r->hall.order; j++)
            fprintf(fp, " %.6g", r->hall.coef[j]);
        fprintf(fp, " (m/V^2j)\n");
        break;
    default: break;
    }
}

static void print_human(FILE *fp, const char *path, const vc_fit_result *r, double conf,
                        int robust)
{
    fprintf(fp, "fit %s %s: %s\n", vc_fit_kind_str(r->kind), path, model_str(r->kind));
    for (int i = 0; i < r->n_params; i++) {
        const vc_fit_param *p = &r->param[i];
        double s;
        const char *u;
        vc_fit_param_display(p, &s, &u);
        fprintf(fp, "  %-12s %12.6g %-7s %.3g %% interval [%.6g, %.6g]\n", p->name,
                p->value * s, u, conf * 100.0, p->lo * s, p->hi * s);
    }
    print_points(fp, r, robust);
    print_kind(fp, r);
}

static void add_interval(cJSON *o, const char *key, double lo, double hi)
{
    char k[64];
    snprintf(k, sizeof k, "%s_ci95", key);
    const double v[2] = {isfinite(lo) ? lo : 0.0, isfinite(hi) ? hi : 0.0};
    cJSON_AddItemToObject(o, k, cJSON_CreateDoubleArray(v, 2));
}

static void add_param(cJSON *o, const vc_fit_param *p, const char *prefix)
{
    char key[64];
    if (p->unit[0])
        snprintf(key, sizeof key, "%s%s_%s", prefix, p->name, p->unit);
    else
        snprintf(key, sizeof key, "%s%s", prefix, p->name);
    vc_app_json_num(o, key, p->value);
    add_interval(o, key, p->lo, p->hi);
}

static void add_array(cJSON *o, const char *key, const double *v, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; i < n; i++)
        cJSON_AddItemToArray(a, isfinite(v[i]) ? cJSON_CreateNumber(v[i]) : cJSON_CreateNull());
    cJSON_AddItemToObject(o, key, a);
}

static cJSON *result_json(const char *path, const vc_fit_result *r, double conf)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "kind", vc_fit_kind_str(r->kind));
    cJSON_AddStringToObject(o, "file", path);
    vc_app_json_num(o, "confidence", conf);
    for (int i = 0; i < r->n_params; i++)
        add_param(o, &r->param[i], "");
    vc_app_json_num(o, "r2", r->r2);
    cJSON_AddNumberToObject(o, "n_points", r->n_points);
    cJSON_AddNumberToObject(o, "n_outliers", r->n_outliers);
    cJSON_AddNumberToObject(o, "n_rows", r->n_rows);
    cJSON_AddItemToObject(o, "outlier_lines", r->n_outliers > 0
                                                  ? cJSON_CreateIntArray(r->outlier_line, r->n_outliers)
                                                  : cJSON_CreateArray());
    char key[48];
    snprintf(key, sizeof key, "residual_rms_%s", r->resid_unit);
    vc_app_json_num(o, key, r->rms);
    if (r->screened && r->n_outliers > 0) {
        snprintf(key, sizeof key, "outlier_residuals_%s", r->resid_unit);
        add_array(o, key, r->outlier_resid, r->n_outliers_shown);
        add_array(o, "outlier_scores_sd", r->outlier_score, r->n_outliers_shown);
        vc_app_json_num(o, "outlier_limit_sd", r->outlier_crit);
        vc_app_json_num(o, "outlier_alpha", r->outlier_alpha);
    }
    vc_app_json_num(o, "dof", r->dof);
    switch (r->kind) {
    case VC_FIT_R:
        if (r->r.have_temp)
            vc_app_json_num(o, "T_mean_K", r->r.t_mean_K);
        break;
    case VC_FIT_L:
        vc_app_json_num(o, "V_step_V", r->l.v_step_V);
        vc_app_json_num(o, "tau_s", r->l.tau_s);
        cJSON_AddNumberToObject(o, "iterations", r->l.iterations);
        break;
    case VC_FIT_DYNAMIC:
        cJSON_AddNumberToObject(o, "filter_window", r->dyn.window);
        vc_app_json_num(o, "condition_number", r->dyn.cond);
        cJSON_AddBoolToObject(o, "ill_conditioned", r->dyn.ill_conditioned);
        vc_app_json_num(o, "noise_i_A", r->dyn.sigma_i_A);
        vc_app_json_num(o, "noise_x_m", r->dyn.sigma_x_m);
        vc_app_json_num(o, "noise_ratio", r->dyn.noise_ratio);
        break;
    case VC_FIT_KFX:
        cJSON_AddNumberToObject(o, "order", r->kfx.order);
        cJSON_AddStringToObject(o, "order_criterion", "BIC");
        cJSON_AddNumberToObject(o, "order_max", r->kfx.order_max);
        cJSON_AddBoolToObject(o, "offset_fitted", r->kfx.offset_fitted);
        vc_app_json_num(o, "i_mean_A", r->kfx.i_mean_A);
        vc_app_json_num(o, "x_min_m", r->kfx.x_min);
        vc_app_json_num(o, "x_max_m", r->kfx.x_max);
        vc_app_json_num(o, "x_center_m", r->kfx.x_center);
        vc_app_json_num(o, "limit_fraction", r->kfx.limit);
        if (r->kfx.limit_lo_found)
            vc_app_json_num(o, "x_limit_lo_m", r->kfx.x_limit_lo);
        else
            cJSON_AddNullToObject(o, "x_limit_lo_m");
        if (r->kfx.limit_hi_found)
            vc_app_json_num(o, "x_limit_hi_m", r->kfx.x_limit_hi);
        else
            cJSON_AddNullToObject(o, "x_limit_hi_m");
        cJSON_AddBoolToObject(o, "limit_within_stroke",
                              r->kfx.limit_lo_found || r->kfx.limit_hi_found);
        vc_app_json_num(o, "x_mid_m", r->kfx.x_mid);
        add_array(o, "coef_N_per_A_per_m_pow_j", r->kfx.coef, r->kfx.order + 1);
        add_array(o, "bic", r->kfx.bic, VC_FIT_MAX_ORDER + 1);
        break;
    case VC_FIT_HALL:
        vc_app_json_num(o, "range_m", r->hall.range_m);
        vc_app_json_num(o, "max_deviation_pct", r->hall.max_dev_pct);
        cJSON_AddNumberToObject(o, "map_order", r->hall.order);
        add_array(o, "map_coef_m_per_V2_pow_j", r->hall.coef, r->hall.order + 1);
        vc_app_json_num(o, "map_max_deviation_pct", r->hall.max_dev_hi_pct);
        break;
    default: break;
    }
    return o;
}

/* The device's model value beside each measured plant.kf / r / l (device.h): what the
 * measurement replaces for the transient's plant and the header. plant.r is at 20 degC
 * (schema), so the model's R(T) is taken back there (R = R20 (1 + alpha (T - 20 degC))). */
static void model_values(const vc_design *d, vc_app_fit_result *res)
{
    vc_device *dev = NULL;
    vc_error e;
    vc_error_clear(&e);
    if (vc_device_new(d, NULL, &dev, &e) != VC_OK) {
        snprintf(res->model_note, sizeof res->model_note, "no model to compare with: %.250s", e.msg);
        return;
    }
    const vc_device_plant *m = vc_device_model(dev);
    for (int k = 0; k < res->wb.n_keys && res->n_model < VC_FIT_MAX_DESIGN_KEYS; k++) {
        const char *key = res->wb.keys[k];
        const vc_device_value *v = strcmp(key, "plant.kf") == 0  ? &m->kf_N_per_A
                                   : strcmp(key, "plant.l") == 0 ? &m->l_H
                                   : strcmp(key, "plant.r") == 0 ? &m->r_ohm
                                                                 : NULL;
        if (!v)
            continue;
        int i = res->n_model++;
        snprintf(res->model_key[i], sizeof res->model_key[i], "%s", key);
        snprintf(res->model_source[i], sizeof res->model_source[i], "%s",
                 vc_device_source_str(v->source));
        res->model_value[i] = v == &m->r_ohm
                                  ? v->value / (1 + m->alpha_per_K * (m->t_ref_K - VC_T20_K))
                                  : v->value;
        res->measured_value[i] = res->wb.values[k];
    }
    vc_device_free(&dev);
}

/* DESIGN.fitted.ini (fit/fit.h vc_fit_write_update), then the device's model value
 * beside each measured value (the model does not depend on the fitted keys). */
static vc_status write_update(const vc_app_fit_opts *o, const vc_fit_result *r,
                              vc_app_fit_result *res, vc_error *err)
{
    vc_status st = vc_fit_write_update(o->update, o->path, o->date, o->fo.confidence, r, &res->wb,
                                       err);
    if (st != VC_OK)
        return st;
    vc_design_file *dm = NULL;
    vc_error em;
    vc_error_clear(&em);
    if (vc_design_load(o->update, NULL, 0, &dm, &em) == VC_OK)
        model_values(&dm->d, res);
    vc_design_free(&dm);
    return VC_OK;
}

static void render_update(FILE *info, const vc_app_fit_result *res)
{
    const char *const *keys = res->wb.keys;
    const double *values = res->wb.values;
    int nk = res->wb.n_keys;
    fprintf(info, "%s %s:", res->wb.merged ? "updated" : "wrote", res->wb.fitted);
    int shown = 0;
    for (int k = 0; k < nk; k++) {
        /* each kf/r/l value went to [plant] and [control] (vc_fit_design_keys): once */
        if (strncmp(keys[k], "control.", 8) == 0)
            continue;
        const char *name = strchr(keys[k], '.') + 1;
        const char *unit = strcmp(name, "kf") == 0 ? "N/A" : strcmp(name, "l") == 0 ? "mH"
                           : strcmp(name, "r") == 0 ? "ohm" : strcmp(name, "hall_x0") == 0 ? "mm"
                                                                                           : "m/V^2";
        double sc = strcmp(unit, "mH") == 0 || strcmp(unit, "mm") == 0 ? 1e3 : 1.0;
        fprintf(info, "%s %s = %.6g %s", shown++ ? "," : "", keys[k], values[k] * sc, unit);
    }
    if (res->wb.kfx_table[0])
        fprintf(info, "%s plant.kfx = %s (the fitted Kf(x), which `firmware` compensates)",
                shown++ ? "," : "", res->wb.kfx_table);
    if (nk > 0 && strncmp(keys[0], "plant.", 6) == 0)
        fprintf(info, "; kf/r/l in [plant] (the actuator `transient` simulates) and [control] "
                      "(what the controller and `firmware` use)");
    else if (nk > 0)
        fprintf(info, "; the firmware header's Hall map");
    fprintf(info, "\n");
    for (int k = 0; k < res->wb.n_replaced; k++)
        fprintf(info, "  replaced %s\n", res->wb.replaced[k]);
    for (int k = 0; k < res->n_model; k++) { /* the design's device beside the bench */
        int l = strcmp(res->model_key[k], "plant.l") == 0, r = strcmp(res->model_key[k], "plant.r") == 0;
        double s = l ? 1e3 : 1.0;
        const char *u = l ? "mH" : r ? "ohm at 20 degC" : "N/A";
        fprintf(info, "  %s measured %.6g %s, the model's (%s) %.6g %s: %+.2f %%\n",
                res->model_key[k], res->measured_value[k] * s, u, res->model_source[k],
                res->model_value[k] * s, u, 100 * (res->measured_value[k] / res->model_value[k] - 1));
    }
    if (res->model_note[0])
        fprintf(info, "  %s\n", res->model_note);
}

/* Read and fit one file. */
static vc_status run_one(vc_fit_kind kind, const char *path, const vc_fit_record_opts *rec,
                         const vc_fit_options *fo, vc_fit_result **out, int *header_meta,
                         vc_error *err)
{
    vc_csv *csv = NULL;
    double *tbuf = NULL;
    vc_fit_data d;
    vc_status st = vc_fit_record_read(kind, path, rec, &csv, err);
    if (st == VC_OK && header_meta) {
        header_meta[0] = csv->header_line;
        header_meta[1] = csv->n_meta;
        header_meta[2] = csv->latin1;
    }
    if (st == VC_OK)
        st = vc_fit_data_from_csv(kind, csv, &d, &tbuf, err);
    if (st == VC_OK)
        st = vc_fit_run(kind, &d, fo, out, err);
    /* a record that does not determine the fit (one current, a constant column) can
     * leave overflowed values, infinite intervals or a NaN R^2: a numerical failure,
     * never a result (exit 3) */
    for (int i = 0; st == VC_OK && i < (*out)->n_params; i++) {
        const vc_fit_param *p = &(*out)->param[i];
        if (!isfinite(p->value) || !isfinite(p->lo) || !isfinite(p->hi) || !isfinite((*out)->r2) ||
            fabs(p->value) > 1e100)
            st = vc_error_set(err, VC_ERR_NUMERIC, path, 0,
                              "the record does not determine %s (%g, interval [%g, %g], R^2 %g): "
                              "vary the excitation (more than one current or position)",
                              p->name, p->value, p->lo, p->hi, (*out)->r2);
    }
    if (st != VC_OK && *out)
        vc_fit_result_free(out);
    free(tbuf);
    vc_csv_free(&csv);
    return st;
}

vc_status vc_app_fit(const vc_app_fit_opts *o, vc_app_fit_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    int hm[3] = {0, 0, 0};
    vc_status st = run_one(o->kind, o->path, &o->rec, &o->fo, &r->r, hm, err);
    r->header_line = hm[0];
    r->n_meta = hm[1];
    r->latin1 = hm[2];
    if (st == VC_OK && o->plot && (st = vc_fit_plot(o->plot, o->path, r->r, err)) == VC_OK)
        r->plotted = 1;
    if (st == VC_OK && o->update &&
        (st = write_update(o, r->r, r, err)) == VC_OK)
        r->updated = 1;
    return st;
}

void vc_app_fit_render_text(FILE *fp, const vc_app_fit_opts *o, const vc_app_fit_result *r)
{
    print_human(fp, o->path, r->r, o->fo.confidence, o->fo.robust);
    if (r->n_meta > 0)
        fprintf(fp, "  header on line %d, after %d line%s of metadata (--header-row N to "
                    "choose another)\n",
                r->header_line, r->n_meta, r->n_meta == 1 ? "" : "s");
    if (r->latin1)
        fprintf(fp, "  the record is not UTF-8: read as Latin-1 (ISO 8859-1)\n");
    if (r->plotted)
        fprintf(fp, "wrote %s\n", o->plot);
    if (r->updated)
        render_update(fp, r);
}

cJSON *vc_app_fit_render_json(const vc_app_fit_opts *o, const vc_app_fit_result *r)
{
    cJSON *j = result_json(o->path, r->r, o->fo.confidence);
    if (r->updated) {
        cJSON_AddStringToObject(j, "fitted_design", r->wb.fitted);
        cJSON_AddBoolToObject(j, "merged", r->wb.merged);
        const char *rep[VC_FIT_MAX_DESIGN_KEYS];
        for (int k = 0; k < r->wb.n_replaced; k++)
            rep[k] = r->wb.replaced[k];
        cJSON_AddItemToObject(j, "replaced", cJSON_CreateStringArray(rep, r->wb.n_replaced));
        cJSON *jm = cJSON_AddArrayToObject(j, "model"); /* the device's value beside each */
        for (int k = 0; k < r->n_model; k++) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "key", r->model_key[k]);
            vc_app_json_num(e, "measured", r->measured_value[k]);
            vc_app_json_num(e, "model", r->model_value[k]);
            cJSON_AddStringToObject(e, "source", r->model_source[k]);
            cJSON_AddItemToArray(jm, e);
        }
        if (r->wb.kfx_table[0])
            cJSON_AddStringToObject(j, "kfx_table", r->wb.kfx_table);
    }
    return j;
}

void vc_app_fit_free(vc_app_fit_result *r)
{
    vc_fit_result_free(&r->r);
}

vc_status vc_app_fit_compare(const vc_app_fit_compare_opts *o, vc_app_fit_compare_result *r,
                             vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_status st = run_one(VC_FIT_KF, o->force_path, &o->rec, &o->fo, &r->a, NULL, err);
    if (st == VC_OK)
        st = run_one(VC_FIT_DYNAMIC, o->emf_path, &o->rec_emf, &o->fo, &r->b, NULL, err);
    if (st != VC_OK)
        return st;
    vc_fit_compare(vc_fit_param_get(r->a, "Kf"), vc_fit_param_get(r->b, "Kf"), o->fo.confidence, &r->cmp);
    return VC_OK;
}

void vc_app_fit_compare_render_text(FILE *fp, const vc_app_fit_compare_opts *o,
                                    const vc_app_fit_compare_result *r)
{
    const vc_fit_param *pf = vc_fit_param_get(r->a, "Kf"), *pe = vc_fit_param_get(r->b, "Kf");
    const vc_fit_comparison *cmp = &r->cmp;
    double pc = o->fo.confidence * 100.0;
    fprintf(fp, "Kf from force (%s) against Kf from back-EMF (%s); 1 N/A = 1 V s/m\n",
            o->force_path, o->emf_path);
    fprintf(fp, "  force     %10.6g N/A  %.3g %% interval [%.6g, %.6g]\n", pf->value, pc, pf->lo,
            pf->hi);
    fprintf(fp, "  back-EMF  %10.6g N/A  %.3g %% interval [%.6g, %.6g]%s\n", pe->value, pc,
            pe->lo, pe->hi, r->b->dyn.ill_conditioned ? " (poorly conditioned record)" : "");
    fprintf(fp, "  difference %+.4g N/A (%+.3g %%), %.3g %% interval [%.4g, %.4g], z = %.3g, "
                "p = %.3g: %s\n",
            cmp->diff, cmp->rel_diff * 100.0, pc, cmp->lo, cmp->hi, cmp->z, cmp->p_value,
            cmp->agree ? "they agree" : "they DISAGREE (check the force sensor, the current "
                                        "sensor, or the position calibration)");
}

cJSON *vc_app_fit_compare_render_json(const vc_app_fit_compare_opts *o,
                                      const vc_app_fit_compare_result *r)
{
    const vc_fit_comparison *cmp = &r->cmp;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "kind", "compare");
    cJSON_AddStringToObject(j, "force_file", o->force_path);
    cJSON_AddStringToObject(j, "emf_file", o->emf_path);
    vc_fit_param p = *vc_fit_param_get(r->a, "Kf");
    snprintf(p.name, sizeof p.name, "Kf_force");
    add_param(j, &p, "");
    p = *vc_fit_param_get(r->b, "Kf");
    snprintf(p.name, sizeof p.name, "Kf_emf");
    add_param(j, &p, "");
    vc_app_json_num(j, "difference_N_per_A", cmp->diff);
    add_interval(j, "difference_N_per_A", cmp->lo, cmp->hi);
    vc_app_json_num(j, "relative_difference", cmp->rel_diff);
    vc_app_json_num(j, "z", cmp->z);
    vc_app_json_num(j, "p_value", cmp->p_value);
    cJSON_AddBoolToObject(j, "agree", cmp->agree);
    cJSON_AddBoolToObject(j, "emf_ill_conditioned", r->b->dyn.ill_conditioned);
    cJSON_AddNumberToObject(j, "r2", r->b->r2);
    cJSON_AddNumberToObject(j, "n_points", r->a->n_points + r->b->n_points);
    cJSON_AddNumberToObject(j, "n_outliers", r->a->n_outliers + r->b->n_outliers);
    return j;
}

void vc_app_fit_compare_free(vc_app_fit_compare_result *r)
{
    vc_fit_result_free(&r->a);
    vc_fit_result_free(&r->b);
}
