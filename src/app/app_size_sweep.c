/* app_size_sweep.c - size --sweep (the design varied in memory, each point sized) and
 * the Pareto front of E_j against the coil mass, on the library's sizing (size/size.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "core/csv.h"
#include "plot/plot.h"

typedef vc_size_session session;
typedef vc_size_optimum optimum;

/* ---- sweep ---- */

enum { SW_NCOL = 8, SW_FEM = 8 };

static vc_status size_sweep_plot(const char *path, const vc_app_sweep *sw, const double *rows,
                                 const double *fem, int n, vc_error *err)
{
    enum { NC = 8 }; /* analytic E_j, h_b, l_b, mass; FEM E_j, E_j with Kf(x), h_b, l_b */
    double *x = malloc((size_t)n * sizeof *x), *col[NC];
    int bad = !x;
    for (int k = 0; k < NC; k++)
        bad |= !(col[k] = malloc((size_t)n * sizeof(double)));
    vc_status st = VC_OK;
    if (bad) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    } else {
        for (int i = 0; i < n; i++) {
            x[i] = vc_app_sweep_display(sw, rows[i * SW_NCOL]);
            col[0][i] = rows[i * SW_NCOL + 4];
            col[1][i] = rows[i * SW_NCOL + 1] * 1e3;
            col[2][i] = rows[i * SW_NCOL + 2] * 1e3;
            col[3][i] = rows[i * SW_NCOL + 5] * 1e3;
            for (int k = 0; k < 4 && fem; k++)
                col[4 + k][i] = fem[i * SW_FEM + (k < 2 ? 2 + k : k - 2)] * (k < 2 ? 1 : 1e3);
        }
        int nf = fem ? 2 : 1;
        vc_series s0[3] = {{"E_j analytic", x, col[0], n, VC_LINE_SOLID, 2},
                           {"E_j FEM, centre Kf", x, col[4], n, VC_LINE_SOLID, 9},
                           {"E_j FEM, Kf(x)", x, col[5], n, VC_LINE_DASHED, 9}};
        vc_series s1[2] = {{"analytic", x, col[1], n, VC_LINE_SOLID, 3}, {"FEM", x, col[6], n, VC_LINE_SOLID, 9}};
        vc_series s2[2] = {{"analytic", x, col[2], n, VC_LINE_SOLID, 4}, {"FEM", x, col[7], n, VC_LINE_SOLID, 9}};
        vc_series s3 = {"mass", x, col[3], n, VC_LINE_SOLID, 5};
        vc_panel pn[4] = {{"E_j (J)", s0, fem ? 3 : 1, 0}, {"h_b (mm)", s1, nf, 0}, {"l_b (mm)", s2, nf, 0},
                          {"mass (g)", &s3, 1, 0}};
        char xl[160];
        snprintf(xl, sizeof xl, "%s (%s)", sw->key, sw->unit);
        vc_figure f = {fem ? "Optimum against the swept key, analytic and FEM-confirmed"
                           : "Optimum against the swept key", xl, 900, 1000, 0};
        st = vc_plot_panels(path, &f, pn, 4, err);
    }
    free(x);
    for (int k = 0; k < NC; k++)
        free(col[k]);
    return st;
}

static vc_status size_sweep_csv(const char *path, const vc_app_sweep *sw, const double *rows,
                                const double *fem, int n, vc_error *err)
{
    char colname[200];
    snprintf(colname, sizeof colname, "%s_%s", sw->key, vc_dim_si_unit(vc_design_key(sw->index)->dim));
    for (char *q = colname; *q; q++)
        if (*q == '.' || *q == '/' || *q == ' ')
            *q = '_';
    const char *names[SW_NCOL + SW_FEM] = {colname, "h_b_m", "l_b_m", "D_m", "E_j_J", "mass_kg",
                                           "solver_relative_difference", "converged",
                                           "fem_h_b_m", "fem_l_b_m", "fem_E_j_J", "fem_E_j_stroke_J",
                                           "fem_kf_ratio", "fem_kkt_residual", "fem_solves",
                                           "fem_converged"};
    if (!fem)
        return vc_csv_write(path, "vcoil size --sweep", names, SW_NCOL, rows, n, err);
    double *all = malloc((size_t)n * (SW_NCOL + SW_FEM) * sizeof *all);
    if (!all)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n; i++) {
        memcpy(&all[i * (SW_NCOL + SW_FEM)], &rows[i * SW_NCOL], SW_NCOL * sizeof *all);
        memcpy(&all[i * (SW_NCOL + SW_FEM) + SW_NCOL], &fem[i * SW_FEM], SW_FEM * sizeof *all);
    }
    vc_status st = vc_csv_write(path, "vcoil size --sweep --field fem", names, SW_NCOL + SW_FEM, all, n, err);
    free(all);
    return st;
}

/* The combined optimum at one value of the key: its row of the table. */
static vc_status size_point(const vc_design *d, const session *ss, int optimizer, double v,
                            double *row, vc_error *err)
{
    vc_actuator_params p;
    vc_sizing_limits lim;
    vc_sizing *s = NULL;
    optimum opt[2];
    memset(opt, 0, sizeof opt);
    vc_actuator_params_from_design(d, &p, NULL, NULL);
    vc_sizing_limits_from_design(d, &lim);
    vc_status st = vc_sizing_new(&p, ss->sp, ss->np, &lim, &s, err);
    if (st == VC_OK)
        st = vc_size_solve(s, d, optimizer, opt, err);
    if (st == VC_OK) {
        const optimum *best = vc_size_first_ok(opt);
        double agree = (opt[0].ok && opt[1].ok)
                           ? fabs(opt[0].pt.E_total_J - opt[1].pt.E_total_J) / opt[0].pt.E_total_J
                           : 0;
        double r[SW_NCOL] = {v, best->pt.h_b_m, best->pt.l_b_m, best->pt.act.D_m, best->pt.E_total_J,
                             best->pt.act.mass_kg, agree,
                             best->r.converged && (!opt[1].ok || opt[1].r.converged)};
        memcpy(row, r, sizeof r);
    }
    vc_size_optimum_clear(opt);
    vc_sizing_free(&s);
    return st;
}

/* The FEM in the loop at one sweep point (size_fem.h), from the analytic optimum. */
static vc_status size_point_fem(const vc_design *d, const session *ss, const vc_app_size_opts *o,
                                double *row, vc_error *err)
{
    vc_size_fem_result *fr = malloc(sizeof *fr);
    if (!fr)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_size_opts so = vc_app_size_lib_opts(o);
    vc_status st = vc_size_fem_session(d, ss, &so, NULL, fr, err);
    if (st == VC_OK) {
        double q[SW_FEM] = {fr->fem.h_b_m, fr->fem.l_b_m, fr->E_centre_total_J, fr->E_stroke_total_J,
                            fr->fem.kf_ratio, fr->kkt_residual, (double)fr->fem_solves, fr->converged};
        memcpy(row, q, sizeof q);
    }
    free(fr);
    return st;
}

vc_status vc_app_size_sweep(vc_design_file *df, const vc_app_size_opts *o, const vc_app_sweep *sw,
                            int set_index, const char *csv, vc_app_size_sweep_result *r, vc_error *err)
{
    r->n = 0;
    r->rows = NULL;
    r->fem = NULL;
    if (vc_device_supports(df->d.actuator.kind, "size --sweep", err) != VC_OK)
        return err->status;
    r->rows = calloc((size_t)sw->steps * SW_NCOL, sizeof *r->rows);
    r->fem = NULL;
    if (!r->rows)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    int fem = (o->field_set ? o->field : df->d.optim.field) == VC_FIELD_FEM;
    if (fem && !(r->fem = calloc((size_t)sw->steps * SW_FEM, sizeof *r->fem)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    session ss;
    memset(&ss, 0, sizeof ss);
    vc_status st = VC_OK;
    for (int i = 0; i < sw->steps && st == VC_OK; i++) {
        double v = vc_app_sweep_value(sw, i);
        st = vc_app_design_set_value(df, sw->index, v, set_index, err);
        if (st == VC_OK && ss.np == 0) /* the profiles are not numeric keys: load them once */
            st = vc_app_size_profiles(&ss, df, o, err);
        if (st == VC_OK)
            st = size_point(&df->d, &ss, o->optimizer, v, &r->rows[i * SW_NCOL], err);
        if (st == VC_OK && fem)
            st = size_point_fem(&df->d, &ss, o, &r->fem[i * SW_FEM], err);
        if (st == VC_OK)
            r->n = i + 1;
    }
    vc_size_session_free(&ss);
    if (st == VC_OK && csv)
        st = size_sweep_csv(csv, sw, r->rows, r->fem, r->n, err);
    if (st == VC_OK && o->plot)
        st = size_sweep_plot(o->plot, sw, r->rows, r->fem, r->n, err);
    return st;
}

void vc_app_size_sweep_render_text(FILE *hum, const vc_app_size_opts *o, const vc_app_sweep *sw,
                                   const vc_app_size_sweep_result *r)
{
    fprintf(hum, "sizing sweep of %s from %.6g to %.6g%s%s in %d steps (Ipopt%s)\n", sw->key,
            vc_app_sweep_display(sw, sw->from), vc_app_sweep_display(sw, sw->to),
            sw->unit[0] ? " " : "", sw->unit, sw->steps, o->optimizer == 2 ? " and NLopt" : "");
    char label[64];
    snprintf(label, sizeof label, "%s %s", sw->name, sw->unit);
    fprintf(hum, "  %10s %10s %10s %10s %12s %10s %8s\n", label, "h_b mm", "l_b mm", "D mm", "E_j J",
            "mass g", "agree");
    for (int i = 0; i < r->n; i++) {
        const double *q = &r->rows[i * SW_NCOL];
        fprintf(hum, "  %10.4g %10.4f %10.4f %10.4f %12.6g %10.4g %8.1e%s\n",
                vc_app_sweep_display(sw, q[0]), q[1] * 1e3, q[2] * 1e3, q[3] * 1e3, q[4], q[5] * 1e3,
                q[6], q[7] ? "" : "  not converged");
    }
    if (!r->fem)
        return;
    fprintf(hum, "FEM-confirmed optimum (Kf from the FEM in the loop, docs/sizing.md)\n");
    fprintf(hum, "  %10s %10s %10s %12s %12s %8s %8s %6s\n", label, "h_b mm", "l_b mm", "E_j J",
            "E_j Kf(x) J", "Kf/eq.7", "KKT", "solves");
    for (int i = 0; i < r->n; i++) {
        const double *q = &r->rows[i * SW_NCOL], *f = &r->fem[i * SW_FEM];
        fprintf(hum, "  %10.4g %10.4f %10.4f %12.6g %12.6g %8.4f %8.1e %6.0f%s\n",
                vc_app_sweep_display(sw, q[0]), f[0] * 1e3, f[1] * 1e3, f[2], f[3], f[4], f[5], f[6],
                f[7] ? "" : "  not converged");
    }
}

cJSON *vc_app_size_sweep_render_json(const vc_app_sweep *sw, const vc_app_size_sweep_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "sweep", sw->key);
    cJSON *arr = cJSON_AddArrayToObject(root, "points");
    static const char *const keys[SW_NCOL - 1] = {"value_si", "h_b_m", "l_b_m", "D_m", "E_j_J",
                                                  "mass_kg", "solver_relative_difference"};
    for (int i = 0; i < r->n; i++) {
        cJSON *j = cJSON_CreateObject();
        for (int k = 0; k < SW_NCOL - 1; k++)
            vc_app_json_num(j, keys[k], r->rows[i * SW_NCOL + k]);
        cJSON_AddBoolToObject(j, "converged", (int)r->rows[i * SW_NCOL + 7]);
        if (r->fem) { /* new keys only */
            const double *f = &r->fem[i * SW_FEM];
            cJSON *jf = cJSON_AddObjectToObject(j, "fem");
            static const char *const fk[SW_FEM - 1] = {"h_b_m", "l_b_m", "E_j_J", "E_j_stroke_J",
                                                       "kf_ratio", "kkt_residual", "fem_solves"};
            for (int k = 0; k < SW_FEM - 1; k++)
                vc_app_json_num(jf, fk[k], f[k]);
            cJSON_AddBoolToObject(jf, "converged", (int)f[7]);
        }
        cJSON_AddItemToArray(arr, j);
    }
    return root;
}

void vc_app_size_sweep_free(vc_app_size_sweep_result *r)
{
    free(r->rows);
    free(r->fem);
    r->fem = NULL;
    r->rows = NULL;
    r->n = 0;
}

/* ---- Pareto front ---- */

static vc_status pareto_outputs(const vc_app_pareto_result *pr, const char *csv, const char *plot,
                                vc_error *err)
{
    enum { NC = 5 };
    int nok = 0;
    double *rows = malloc((size_t)(pr->n > 0 ? pr->n : 1) * NC * sizeof *rows);
    double *x = malloc((size_t)(pr->n > 0 ? pr->n : 1) * sizeof *x);
    double *y = malloc((size_t)(pr->n > 0 ? pr->n : 1) * sizeof *y);
    vc_status st = rows && x && y ? VC_OK : vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; st == VC_OK && i < pr->n; i++) {
        const vc_app_pareto_point *p = &pr->pt[i];
        if (!p->ok)
            continue;
        double r[NC] = {p->mass_max_kg, p->mass_kg, p->h_b_m, p->l_b_m, p->E_j_J};
        memcpy(&rows[nok * NC], r, sizeof r);
        x[nok] = p->mass_kg * 1e3;
        y[nok++] = p->E_j_J;
    }
    const char *names[NC] = {"mass_max_kg", "mass_kg", "h_b_m", "l_b_m", "E_j_J"};
    if (st == VC_OK && csv)
        st = vc_csv_write(csv, "vcoil size --pareto: minimum E_j for each coil-mass limit", names, NC,
                          rows, nok, err);
    if (st == VC_OK && plot && nok > 1) {
        vc_series sr = {"Pareto front", x, y, nok, VC_LINE_SOLID, 2};
        vc_panel pn = {"E_j (J)", &sr, 1, 1};
        vc_figure f = {"Joule energy against coil mass", "coil mass (g)", 900, 600, 0};
        st = vc_plot_panels(plot, &f, &pn, 1, err);
    }
    free(rows);
    free(x);
    free(y);
    return st;
}

vc_status vc_app_size_pareto(const vc_design *d, const vc_size_result *r, int n, const char *csv,
                             const char *plot, vc_app_pareto_result *pr, vc_error *err)
{
    pr->n = 0;
    pr->pt = NULL;
    if (vc_device_supports(d->actuator.kind, "size --pareto", err) != VC_OK)
        return err->status;
    pr->pt = calloc((size_t)(n > 0 ? n : 1), sizeof *pr->pt);
    if (!pr->pt || n < 2 || !r->best)
        return vc_error_set(err, pr->pt ? VC_ERR_USAGE : VC_ERR_NOMEM, NULL, 0,
                            pr->pt ? "pareto: needs 2 or more points after a sizing" : "out of memory");
    double m_free = fmax(r->best->pt.act.mass_kg, 1e-6);
    for (int i = 0; i < n; i++) {
        vc_app_pareto_point *p = &pr->pt[i];
        vc_sizing_limits l2 = r->lim;
        l2.mass_max_kg = m_free * (0.15 + 0.85 * i / (n - 1));
        p->mass_max_kg = l2.mass_max_kg;
        vc_sizing *s = NULL;
        optimum opt[2];
        memset(opt, 0, sizeof opt);
        vc_status st = vc_sizing_new(&r->p, r->ss.sp, r->ss.np, &l2, &s, err);
        if (st == VC_OK)
            st = vc_size_solve(s, d, 1, opt, err);
        if (st == VC_OK) {
            p->ok = opt[0].r.converged;
            p->mass_kg = opt[0].pt.act.mass_kg;
            p->h_b_m = opt[0].pt.h_b_m;
            p->l_b_m = opt[0].pt.l_b_m;
            p->E_j_J = opt[0].pt.E_total_J;
            snprintf(p->status, sizeof p->status, "%s", opt[0].r.status_msg);
        }
        /* a mass limit that cannot be met is skipped without a row (VC_ERR_CHECK) */
        if (st == VC_OK)
            pr->n = i + 1;
        vc_size_optimum_clear(opt);
        vc_sizing_free(&s);
        if (st == VC_ERR_CHECK) {
            p->status[0] = '\0';
            pr->n = i + 1;
            p->mass_max_kg = -1; /* no row */
        } else if (st != VC_OK) {
            return st;
        }
    }
    return pareto_outputs(pr, csv, plot, err);
}

void vc_app_pareto_render_text(FILE *hum, const vc_app_pareto_result *pr)
{
    fprintf(hum, "Pareto front E_j / mass (epsilon constraint on the mass, Ipopt)\n");
    fprintf(hum, "  %10s %10s %10s %12s\n", "mass g", "h_b mm", "l_b mm", "E_j J");
    for (int i = 0; i < pr->n; i++) {
        const vc_app_pareto_point *p = &pr->pt[i];
        if (p->ok)
            fprintf(hum, "  %10.4g %10.4f %10.4f %12.6g\n", p->mass_kg * 1e3, p->h_b_m * 1e3,
                    p->l_b_m * 1e3, p->E_j_J);
        else if (p->mass_max_kg >= 0)
            fprintf(hum, "  %10.4g   infeasible (%s)\n", p->mass_max_kg * 1e3, p->status);
    }
}

cJSON *vc_app_pareto_render_json(const vc_app_pareto_result *pr)
{
    cJSON *root = cJSON_CreateObject();
    cJSON *arr = cJSON_AddArrayToObject(root, "pareto");
    for (int i = 0; i < pr->n; i++) {
        const vc_app_pareto_point *p = &pr->pt[i];
        if (!p->ok)
            continue;
        cJSON *j = cJSON_CreateObject();
        vc_app_json_num(j, "mass_kg", p->mass_kg);
        vc_app_json_num(j, "h_b_m", p->h_b_m);
        vc_app_json_num(j, "l_b_m", p->l_b_m);
        vc_app_json_num(j, "E_j_J", p->E_j_J);
        cJSON_AddItemToArray(arr, j);
    }
    return root;
}

void vc_app_pareto_free(vc_app_pareto_result *pr)
{
    free(pr->pt);
    pr->pt = NULL;
    pr->n = 0;
}