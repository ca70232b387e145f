/* cmd_fit.c - `vcoil fit KIND FILE.csv` and `vcoil fit compare`: bench fits (paper 3.1). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/csv.h"
#include "core/fileio.h"
#include "app/plot.h"
#include "fit/fit.h"

int vc_cli_fit(int argc, char **argv);

static const char USAGE[] =
    "usage: vcoil fit KIND FILE.csv [--json] [--plot F.png] [--update DESIGN] [options]\n"
    "       vcoil fit compare KF.csv DYNAMIC.csv [--json] [options]\n"
    "Bench fits of a built actuator (paper 3.1) with 95 % intervals. KIND and its columns\n"
    "(any order, extra columns allowed):\n"
    "  kf       i_A,F_N            F = Kf i + F0, outliers rejected (bisquare)\n"
    "  r        i_A,V_V[,T_degC]   V = R i + V0; with T_degC also R at 20 degC\n"
    "  l        t_s,V_V,i_A        blocked-coil voltage step: i = (V/R)(1 - exp(-(t-t0) R/L))\n"
    "  dynamic  t_s,V_V,i_A,x_m    V = R i + L di/dt + Kf dx/dt (eq. 4), regression-filter\n"
    "                              derivatives; warns when the record is poorly conditioned\n"
    "  kfx      x_m,i_A,F_N        Kf(x) polynomial, order by BIC: centre, loss at the stroke\n"
    "                              ends, the stroke limit where Kf falls to --limit of the centre\n"
    "  hall     x_m,U_front_V,U_rear_V  x = k (U_front^2 - U_rear^2) + x0 (eq. 2), deviation\n"
    "                              from linearity in %% of range, and a higher-order map\n"
    "  compare  Kf from force (kf) against Kf from back-EMF (dynamic), 1 N/A = 1 V s/m\n"
    "options:\n"
    "  --json              JSON on stdout (SI, unit in each key), the summary on stderr\n"
    "  --plot F.png        data, fit and residuals (.png, .svg or .pdf)\n"
    "  --update DESIGN     write DESIGN.fitted.ini with the measured kf / r / l set in\n"
    "                      [plant] and [control] (the original is never changed; a\n"
    "                      .fitted.ini copy is updated in place, so fits combine)\n"
    "  --confidence P      interval level (default 0.95)\n"
    "  --no-robust         keep every point (no outlier rejection)\n"
    "  --window N          dynamic: filter window in samples (odd; default about 1 ms)\n"
    "  --cond-warn C       dynamic: warn above this condition number (default 30)\n"
    "  --max-order N       kfx: highest polynomial order tried (default 6)\n"
    "  --limit F           kfx: stroke-limit fraction of the centre Kf (default 0.82)\n"
    "  --order N           hall: order of the higher-order map (default: BIC over 2..5)\n"
    "  --alpha A           r: temperature coefficient in 1/K (default copper, 0.00393)\n"
    "exit codes: 0 ok, 1 usage, 2 bad input (file:line), 3 the fit did not converge\n";

typedef struct {
    vc_fit_options fo;
    const char *plot;
    const char *update;
} fit_cli;

static int parse_num(const char *name, const char *value, double lo, double hi, double *out)
{
    char *end = NULL;
    double v = strtod(value, &end);
    if (!end || *end != '\0' || !(v >= lo && v <= hi)) {
        fprintf(stderr, "vcoil: error: %s %s (expected a number in [%g, %g])\n", name, value, lo,
                hi);
        return 1;
    }
    *out = v;
    return 0;
}

static int on_opt(const char *name, const char *value, void *user)
{
    fit_cli *o = user;
    double v = 0.0;
    if (strcmp(name, "--plot") == 0)
        o->plot = value;
    else if (strcmp(name, "--update") == 0)
        o->update = value;
    else if (strcmp(name, "--no-robust") == 0)
        o->fo.robust = 0;
    else if (strcmp(name, "--confidence") == 0) {
        if (parse_num(name, value, 0.5, 0.9999, &o->fo.confidence))
            return 1;
    } else if (strcmp(name, "--window") == 0) {
        if (parse_num(name, value, 5, 255, &v))
            return 1;
        o->fo.filter_window = (int)v;
    } else if (strcmp(name, "--cond-warn") == 0) {
        if (parse_num(name, value, 1, 1e12, &o->fo.cond_warn))
            return 1;
    } else if (strcmp(name, "--max-order") == 0) {
        if (parse_num(name, value, 0, VC_FIT_MAX_ORDER, &v))
            return 1;
        o->fo.kfx_max_order = (int)v;
    } else if (strcmp(name, "--limit") == 0) {
        if (parse_num(name, value, 0.01, 0.999, &o->fo.kfx_limit))
            return 1;
    } else if (strcmp(name, "--order") == 0) {
        if (parse_num(name, value, 1, VC_FIT_MAX_ORDER, &v))
            return 1;
        o->fo.hall_order = (int)v;
    } else if (strcmp(name, "--alpha") == 0) {
        if (parse_num(name, value, 0, 0.1, &o->fo.alpha_per_K))
            return 1;
    }
    return 0;
}

/* How a parameter is shown to people: scale and unit. */
static void display(const vc_fit_param *p, double *scale, const char **unit)
{
    *scale = 1.0;
    *unit = p->unit;
    if (strcmp(p->unit, "N_per_A") == 0)
        *unit = "N/A";
    else if (strcmp(p->unit, "H") == 0) {
        *scale = 1e3;
        *unit = "mH";
    } else if (strcmp(p->unit, "m") == 0) {
        *scale = 1e3;
        *unit = "mm";
    } else if (strcmp(p->unit, "s") == 0) {
        *scale = 1e6;
        *unit = "us";
    } else if (strcmp(p->unit, "m_per_V2") == 0) {
        *scale = 1e3;
        *unit = "mm/V^2";
    } else if (p->unit[0] == '\0') {
        *scale = 100.0;
        *unit = "%";
    }
}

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

static void print_human(FILE *fp, const char *path, const vc_fit_result *r, double conf,
                        int robust)
{
    fprintf(fp, "fit %s %s: %s\n", vc_fit_kind_str(r->kind), path, model_str(r->kind));
    for (int i = 0; i < r->n_params; i++) {
        const vc_fit_param *p = &r->param[i];
        double s;
        const char *u;
        display(p, &s, &u);
        fprintf(fp, "  %-12s %12.6g %-7s %.3g %% interval [%.6g, %.6g]\n", p->name,
                p->value * s, u, conf * 100.0, p->lo * s, p->hi * s);
    }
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
    switch (r->kind) {
    case VC_FIT_R:
        if (r->r.have_temp)
            fprintf(fp, "  R is at the mean coil temperature %.4g degC; R_20degC from the "
                        "linear copper law\n",
                    r->r.t_mean_K - 273.15);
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
            break;
        }
        if (r->kfx.limit_lo_found)
            fprintf(fp, " x = %.4g mm and", r->kfx.x_limit_lo * 1e3);
        else
            fprintf(fp, " not reached down to %.4g mm and", r->kfx.x_min * 1e3);
        if (r->kfx.limit_hi_found)
            fprintf(fp, " x = %.4g mm\n", r->kfx.x_limit_hi * 1e3);
        else
            fprintf(fp, " not reached up to %.4g mm (not extrapolated)\n", r->kfx.x_max * 1e3);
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

static void add_interval(cJSON *o, const char *key, double lo, double hi)
{
    char k[64];
    snprintf(k, sizeof k, "%s_ci95", key);
    cJSON *a = cJSON_CreateArray();
    cJSON_AddItemToArray(a, cJSON_CreateNumber(isfinite(lo) ? lo : 0.0));
    cJSON_AddItemToArray(a, cJSON_CreateNumber(isfinite(hi) ? hi : 0.0));
    cJSON_AddItemToObject(o, k, a);
}

static void add_param(cJSON *o, const vc_fit_param *p, const char *prefix)
{
    char key[64];
    if (p->unit[0])
        snprintf(key, sizeof key, "%s%s_%s", prefix, p->name, p->unit);
    else
        snprintf(key, sizeof key, "%s%s", prefix, p->name);
    vc_cli_json_num(o, key, p->value);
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
    vc_cli_json_num(o, "confidence", conf);
    for (int i = 0; i < r->n_params; i++)
        add_param(o, &r->param[i], "");
    vc_cli_json_num(o, "r2", r->r2);
    cJSON_AddNumberToObject(o, "n_points", r->n_points);
    cJSON_AddNumberToObject(o, "n_outliers", r->n_outliers);
    cJSON_AddNumberToObject(o, "n_rows", r->n_rows);
    cJSON *ol = cJSON_CreateArray();
    for (int i = 0; i < r->n_outliers; i++)
        cJSON_AddItemToArray(ol, cJSON_CreateNumber(r->outlier_line[i]));
    cJSON_AddItemToObject(o, "outlier_lines", ol);
    char key[48];
    snprintf(key, sizeof key, "residual_rms_%s", r->resid_unit);
    vc_cli_json_num(o, key, r->rms);
    vc_cli_json_num(o, "dof", r->dof);
    switch (r->kind) {
    case VC_FIT_R:
        if (r->r.have_temp)
            vc_cli_json_num(o, "T_mean_K", r->r.t_mean_K);
        break;
    case VC_FIT_L:
        vc_cli_json_num(o, "V_step_V", r->l.v_step_V);
        vc_cli_json_num(o, "tau_s", r->l.tau_s);
        cJSON_AddNumberToObject(o, "iterations", r->l.iterations);
        break;
    case VC_FIT_DYNAMIC:
        cJSON_AddNumberToObject(o, "filter_window", r->dyn.window);
        vc_cli_json_num(o, "condition_number", r->dyn.cond);
        cJSON_AddBoolToObject(o, "ill_conditioned", r->dyn.ill_conditioned);
        vc_cli_json_num(o, "noise_i_A", r->dyn.sigma_i_A);
        vc_cli_json_num(o, "noise_x_m", r->dyn.sigma_x_m);
        vc_cli_json_num(o, "noise_ratio", r->dyn.noise_ratio);
        break;
    case VC_FIT_KFX:
        cJSON_AddNumberToObject(o, "order", r->kfx.order);
        cJSON_AddStringToObject(o, "order_criterion", "BIC");
        cJSON_AddNumberToObject(o, "order_max", r->kfx.order_max);
        cJSON_AddBoolToObject(o, "offset_fitted", r->kfx.offset_fitted);
        vc_cli_json_num(o, "i_mean_A", r->kfx.i_mean_A);
        vc_cli_json_num(o, "x_min_m", r->kfx.x_min);
        vc_cli_json_num(o, "x_max_m", r->kfx.x_max);
        vc_cli_json_num(o, "x_center_m", r->kfx.x_center);
        vc_cli_json_num(o, "limit_fraction", r->kfx.limit);
        if (r->kfx.limit_lo_found)
            vc_cli_json_num(o, "x_limit_lo_m", r->kfx.x_limit_lo);
        else
            cJSON_AddNullToObject(o, "x_limit_lo_m");
        if (r->kfx.limit_hi_found)
            vc_cli_json_num(o, "x_limit_hi_m", r->kfx.x_limit_hi);
        else
            cJSON_AddNullToObject(o, "x_limit_hi_m");
        cJSON_AddBoolToObject(o, "limit_within_stroke",
                              r->kfx.limit_lo_found || r->kfx.limit_hi_found);
        vc_cli_json_num(o, "x_mid_m", r->kfx.x_mid);
        add_array(o, "coef_N_per_A_per_m_pow_j", r->kfx.coef, r->kfx.order + 1);
        add_array(o, "bic", r->kfx.bic, VC_FIT_MAX_ORDER + 1);
        break;
    case VC_FIT_HALL:
        vc_cli_json_num(o, "range_m", r->hall.range_m);
        vc_cli_json_num(o, "max_deviation_pct", r->hall.max_dev_pct);
        cJSON_AddNumberToObject(o, "map_order", r->hall.order);
        add_array(o, "map_coef_m_per_V2_pow_j", r->hall.coef, r->hall.order + 1);
        vc_cli_json_num(o, "map_max_deviation_pct", r->hall.max_dev_hi_pct);
        break;
    default: break;
    }
    return o;
}

/* A row's abscissa with its index, so qsort (which takes no user pointer) can order
 * rows by x: hall records follow the movement back and forth. */
typedef struct {
    double x;
    int row;
} x_row;

static int cmp_x_row(const void *a, const void *b)
{
    double u = ((const x_row *)a)->x, v = ((const x_row *)b)->x;
    return (u > v) - (u < v);
}

/* Data, fit, outliers; residuals (hall: deviations of both maps in % of range).
 * Residuals are drawn in milli-units when they are small, so the axis carries its
 * unit in the label and not as a PLplot exponent that collides with the panel above. */
static int plot_result(const char *png, const char *path, const vc_fit_result *r,
                       vc_error *err)
{
    int n = r->n_rows;
    double xs = 1.0, ys = 1.0;
    const char *xl = r->xlabel, *yl = r->ylabel;
    if (r->kind == VC_FIT_KFX) {
        xs = 1e3;
        xl = "position x (mm)";
    } else if (r->kind == VC_FIT_HALL) {
        ys = 1e3;
        yl = "reference position x (mm)";
    } else if (r->kind == VC_FIT_L) {
        xs = 1e3;
        xl = "time t (ms)";
    }
    size_t nn = (size_t)(n > 0 ? n : 1);
    double *buf = malloc(sizeof(double) * nn * 13);
    x_row *idx = malloc(sizeof(x_row) * nn);
    if (!buf || !idx) {
        free(buf);
        free(idx);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the plot");
    }
    double *x = buf, *y = buf + n, *f = buf + 2 * n, *res = buf + 3 * n, *ox = buf + 4 * n,
           *oy = buf + 5 * n, *f2 = buf + 6 * n, *res2 = buf + 7 * n, *ux = buf + 8 * n,
           *ur = buf + 9 * n, *sx = buf + 10 * n, *sf = buf + 11 * n, *sf2 = buf + 12 * n;
    int no = 0, nu = 0;
    int hall = r->kind == VC_FIT_HALL;
    double range = hall ? r->hall.range_m : 1.0, rmax = 0.0;
    for (int j = 0; j < n; j++)
        if (r->used[j])
            rmax = fmax(rmax, fabs(r->y[j] - r->yfit[j]));
    const char *ru = r->kind == VC_FIT_KFX ? "N/A" : r->resid_unit;
    char rl[64];
    double rs = 1.0;
    if (hall) {
        rs = 100.0 / range;
        snprintf(rl, sizeof rl, "deviation (%% of range)");
    } else if (rmax < 0.05 && strcmp(ru, "N/A") != 0) {
        rs = 1e3;
        snprintf(rl, sizeof rl, "residual (m%s)", ru);
    } else {
        snprintf(rl, sizeof rl, "residual (%s)", ru);
    }
    for (int j = 0; j < n; j++) {
        x[j] = r->x[j] * xs;
        y[j] = r->y[j] * ys;
        f[j] = r->yfit[j] * ys;
        res[j] = (r->y[j] - r->yfit[j]) * rs;
        if (r->yfit2) {
            f2[j] = r->yfit2[j] * ys;
            res2[j] = (r->y[j] - r->yfit2[j]) * rs;
        }
        if (!r->used[j]) {
            ox[no] = x[j];
            oy[no] = y[j];
            no++;
        } else {
            ux[nu] = x[j];
            ur[nu] = res[j];
            nu++;
        }
    }
    /* the maps of a hall record are functions of s: drawn as lines over sorted s */
    const double *fx = x, *fy = f, *fy2 = f2;
    if (hall) {
        for (int j = 0; j < n; j++)
            idx[j] = (x_row){x[j], j};
        qsort(idx, (size_t)n, sizeof idx[0], cmp_x_row);
        for (int j = 0; j < n; j++) {
            sx[j] = idx[j].x;
            sf[j] = f[idx[j].row];
            sf2[j] = r->yfit2 ? f2[idx[j].row] : 0.0;
        }
        fx = sx;
        fy = sf;
        fy2 = sf2;
    }
    int dense = n > 400;
    vc_series top[4];
    int ntop = 0;
    top[ntop++] = (vc_series){"data", x, y, n, dense ? VC_LINE_SOLID : VC_LINE_POINTS, 1};
    /* on a dense record the fit lies on the data: dashed, so both stay visible */
    top[ntop++] = (vc_series){"fit", fx, fy, n, dense && !hall ? VC_LINE_DASHED : VC_LINE_SOLID,
                              3};
    /* l and dynamic leave rows unfitted (before the step, filter ends), not outliers */
    if (r->kind == VC_FIT_L || r->kind == VC_FIT_DYNAMIC)
        no = 0;
    if (no > 0)
        top[ntop++] = (vc_series){"outliers", ox, oy, no, VC_LINE_POINTS, 2};
    if (r->yfit2)
        top[ntop++] = (vc_series){"higher-order map", fx, fy2, n, VC_LINE_SOLID, 4};
    vc_series bot[2] = {
        {hall ? "linear map" : "residual (points used)", ux, ur, nu,
         dense && !hall ? VC_LINE_SOLID : VC_LINE_POINTS, 1},
        {"higher-order map", x, res2, n, VC_LINE_POINTS, 4},
    };
    vc_panel panels[2] = {{yl, top, ntop, 0}, {rl, bot, r->yfit2 ? 2 : 1, 0}};
    char title[512];
    snprintf(title, sizeof title, "vcoil fit %s %s", vc_fit_kind_str(r->kind), path);
    vc_figure fig = {title, xl, 0, 0, 0};
    vc_status s = vc_plot_panels(png, &fig, panels, 2, err);
    free(idx);
    free(buf);
    return s;
}

static int write_update(const char *design, const char *csv, const vc_fit_result *r,
                        double conf, FILE *info)
{
    const char *keys[VC_FIT_MAX_DESIGN_KEYS];
    double values[VC_FIT_MAX_DESIGN_KEYS];
    int nk = vc_fit_design_keys(r, keys, values);
    vc_error err;
    vc_error_clear(&err);
    vc_design_file *df = NULL;
    if (vc_design_load(design, NULL, 0, &df, &err) != VC_OK)
        return vc_cli_fail(&err);
    vc_design_free(&df);
    char *text = NULL;
    if (vc_file_read_all(design, &text, NULL, &err) != VC_OK)
        return vc_cli_fail(&err);
    for (int k = 0; k < nk; k++) {
        const char *name = strchr(keys[k], '.') + 1;
        const vc_fit_param *p = NULL;
        for (int i = 0; i < r->n_params && !p; i++) {
            const char *pn = r->param[i].name;
            if ((strcmp(name, "kf") == 0 && strcmp(pn, "Kf") == 0) ||
                (strcmp(name, "l") == 0 && strcmp(pn, "L") == 0) ||
                (strcmp(name, "r") == 0 && strcmp(pn, r->r.have_temp ? "R_20degC" : "R") == 0))
                p = &r->param[i];
        }
        char note[600];
        double s = 1.0;
        const char *u = "";
        if (p)
            display(p, &s, &u);
        snprintf(note, sizeof note, "vcoil fit %s %s: %.3g %% interval [%.6g, %.6g] %s",
                 vc_fit_kind_str(r->kind), csv, conf * 100.0, p ? p->lo * s : 0.0,
                 p ? p->hi * s : 0.0, u);
        char *next = vc_fit_update_ini(text, 1, &keys[k], &values[k], note);
        free(text);
        text = next;
        if (!text) {
            fprintf(stderr, "vcoil: error: out of memory updating %s\n", design);
            return VC_EXIT_NUMERIC;
        }
    }
    char out[1100];
    vc_fit_update_path(design, out, sizeof out);
    /* the result must load as a design before it is written */
    vc_design_file *chk = NULL;
    vc_status st = vc_design_new(&chk, &err);
    if (st == VC_OK)
        st = vc_design_parse_string(chk, text, out, &err);
    if (st == VC_OK)
        st = vc_design_check(chk, &err);
    vc_design_free(&chk);
    if (st != VC_OK) {
        free(text);
        vc_error_prefix(&err, "updated design does not load: ");
        return vc_cli_fail(&err);
    }
    vc_afile f;
    /* the original design is an input the command may not overwrite; a fitted copy
     * (out == design) is replaced atomically */
    const char *inputs[2] = {csv, design};
    st = vc_afile_open(&f, out, inputs, strcmp(out, design) == 0 ? 1 : 2, &err);
    if (st == VC_OK) {
        fputs(text, f.fp);
        st = vc_afile_commit(&f, &err);
    }
    free(text);
    if (st != VC_OK)
        return vc_cli_fail(&err);
    /* each value went to [plant] and [control] (vc_fit_design_keys): name it once */
    fprintf(info, "wrote %s:", out);
    int shown = 0;
    for (int k = 0; k < nk; k++) {
        if (strncmp(keys[k], "plant.", 6) != 0)
            continue;
        const char *unit = strstr(keys[k], "kf") ? "N/A" : strstr(keys[k], ".l") ? "mH" : "ohm";
        double sc = strcmp(unit, "mH") == 0 ? 1e3 : 1.0;
        fprintf(info, "%s %s = %.6g %s", shown++ ? "," : "", keys[k] + 6, values[k] * sc, unit);
    }
    fprintf(info, " in [plant] (the actuator `transient` simulates) and [control] (what the "
                  "controller and `firmware` use)\n");
    return VC_EXIT_OK;
}

/* Read and fit one file; prints the error and returns its exit code on failure. */
static int run_one(vc_fit_kind kind, const char *path, const vc_fit_options *fo,
                   vc_fit_result **out)
{
    vc_error err;
    vc_error_clear(&err);
    vc_csv *csv = NULL;
    double *tbuf = NULL;
    vc_fit_data d;
    vc_status st = vc_csv_read(path, &csv, &err);
    if (st == VC_OK)
        st = vc_fit_data_from_csv(kind, csv, &d, &tbuf, &err);
    if (st == VC_OK)
        st = vc_fit_run(kind, &d, fo, out, &err);
    free(tbuf);
    vc_csv_free(&csv);
    return st == VC_OK ? VC_EXIT_OK : vc_cli_fail(&err);
}

static int cmd_compare(const vc_cli_common *c, const fit_cli *o)
{
    if (c->n_pos != 3) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    if (o->plot || o->update)
        return vc_cli_usage("fit compare takes no --plot or --update");
    vc_fit_result *a = NULL, *b = NULL;
    int rc = run_one(VC_FIT_KF, c->pos[1], &o->fo, &a);
    if (rc == 0)
        rc = run_one(VC_FIT_DYNAMIC, c->pos[2], &o->fo, &b);
    if (rc) {
        vc_fit_result_free(&a);
        return rc;
    }
    const vc_fit_param *pf = vc_fit_param_get(a, "Kf"), *pe = vc_fit_param_get(b, "Kf");
    vc_fit_comparison cmp;
    vc_fit_compare(pf, pe, o->fo.confidence, &cmp);
    FILE *fp = c->json ? stderr : stdout;
    double pc = o->fo.confidence * 100.0;
    fprintf(fp, "Kf from force (%s) against Kf from back-EMF (%s); 1 N/A = 1 V s/m\n",
            c->pos[1], c->pos[2]);
    fprintf(fp, "  force     %10.6g N/A  %.3g %% interval [%.6g, %.6g]\n", pf->value, pc, pf->lo,
            pf->hi);
    fprintf(fp, "  back-EMF  %10.6g N/A  %.3g %% interval [%.6g, %.6g]%s\n", pe->value, pc,
            pe->lo, pe->hi, b->dyn.ill_conditioned ? " (poorly conditioned record)" : "");
    fprintf(fp, "  difference %+.4g N/A (%+.3g %%), %.3g %% interval [%.4g, %.4g], z = %.3g, "
                "p = %.3g: %s\n",
            cmp.diff, cmp.rel_diff * 100.0, pc, cmp.lo, cmp.hi, cmp.z, cmp.p_value,
            cmp.agree ? "they agree" : "they DISAGREE (check the force sensor, the current "
                                       "sensor, or the position calibration)");
    if (c->json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "kind", "compare");
        cJSON_AddStringToObject(j, "force_file", c->pos[1]);
        cJSON_AddStringToObject(j, "emf_file", c->pos[2]);
        vc_fit_param p = *pf;
        snprintf(p.name, sizeof p.name, "Kf_force");
        add_param(j, &p, "");
        p = *pe;
        snprintf(p.name, sizeof p.name, "Kf_emf");
        add_param(j, &p, "");
        vc_cli_json_num(j, "difference_N_per_A", cmp.diff);
        add_interval(j, "difference_N_per_A", cmp.lo, cmp.hi);
        vc_cli_json_num(j, "relative_difference", cmp.rel_diff);
        vc_cli_json_num(j, "z", cmp.z);
        vc_cli_json_num(j, "p_value", cmp.p_value);
        cJSON_AddBoolToObject(j, "agree", cmp.agree);
        cJSON_AddBoolToObject(j, "emf_ill_conditioned", b->dyn.ill_conditioned);
        cJSON_AddNumberToObject(j, "r2", b->r2);
        cJSON_AddNumberToObject(j, "n_points", a->n_points + b->n_points);
        cJSON_AddNumberToObject(j, "n_outliers", a->n_outliers + b->n_outliers);
        rc = vc_cli_print_json(j);
    }
    vc_fit_result_free(&a);
    vc_fit_result_free(&b);
    return rc;
}

int vc_cli_fit(int argc, char **argv)
{
    static const char *const own[] = {"--plot", "--update", "--confidence", "--window",
                                      "--cond-warn", "--max-order", "--limit", "--order",
                                      "--alpha", NULL};
    static const char *const flags[] = {"--no-robust", NULL};
    vc_cli_common c;
    fit_cli o;
    memset(&o, 0, sizeof o);
    vc_fit_options_default(&o.fo);
    o.fo.log = vc_cli_log;
    int rc = vc_cli_parse(argc, argv, own, flags, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_sets > 0)
        return vc_cli_usage("fit reads no design: --set does not apply");
    if (c.n_pos < 1) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    if (strcmp(c.pos[0], "compare") == 0)
        return cmd_compare(&c, &o);
    int kind = vc_fit_kind_parse(c.pos[0]);
    if (kind < 0)
        return vc_cli_usage("unknown fit kind '%s' (kf, r, l, dynamic, kfx, hall or compare)",
                            c.pos[0]);
    if (c.n_pos != 2) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    if (o.update && (kind == VC_FIT_KFX || kind == VC_FIT_HALL))
        return vc_cli_usage("--update: the design schema has no key for the %s result "
                            "(kf, r, l and dynamic set plant.* and control.* kf, r, l)",
                            c.pos[0]);
    const char *path = c.pos[1];
    vc_fit_result *r = NULL;
    rc = run_one((vc_fit_kind)kind, path, &o.fo, &r);
    if (rc)
        return rc;
    FILE *fp = c.json ? stderr : stdout;
    print_human(fp, path, r, o.fo.confidence, o.fo.robust);
    if (o.plot) {
        vc_error err;
        vc_error_clear(&err);
        if (plot_result(o.plot, path, r, &err) != VC_OK) {
            vc_fit_result_free(&r);
            return vc_cli_fail(&err);
        }
        fprintf(fp, "wrote %s\n", o.plot);
    }
    if (o.update && (rc = write_update(o.update, path, r, o.fo.confidence, fp)) != 0) {
        vc_fit_result_free(&r);
        return rc;
    }
    if (c.json) {
        cJSON *j = result_json(path, r, o.fo.confidence);
        if (o.update) {
            char out[1100];
            vc_fit_update_path(o.update, out, sizeof out);
            cJSON_AddStringToObject(j, "fitted_design", out);
        }
        rc = vc_cli_print_json(j);
    }
    vc_fit_result_free(&r);
    return rc;
}
