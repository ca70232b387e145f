/* size_sweep.c - the profiles of a sizing (optim.profiles or the caller's, optim.weights),
 * size --sweep (the design varied in memory, each point sized, with the FEM in the loop
 * when the field is fem) and the Pareto front of E_j against the coil mass (the epsilon
 * constraint on the mass; Miettinen, Nonlinear Multiobjective Optimization, 1999),
 * with their tables and figures (docs/sizing.md). The text and JSON are the app's. */
#include "size/size.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "device/device.h"
#include "plot/plot.h"

typedef vc_size_session session;
typedef vc_size_optimum optimum;

/* The profiles of a sizing (the specs, else the design's optim.profiles against its folder)
 * with their weights (optim.weights when optim.objective = weighted, else 1). */
vc_status vc_size_profiles(vc_size_session *ss, const vc_design_file *df, const char *const *specs,
                           int n_specs, vc_error *err)
{
    const char *list[VC_SIZE_MAX_PROFILES];
    int n = 0;
    char buf[VC_SIZE_MAX_PROFILES][VC_PATH_MAX];
    if (n_specs > 0) {
        for (int k = 0; k < n_specs && k < VC_SIZE_MAX_PROFILES; k++)
            list[n++] = specs[k];
    } else {
        n = vc_design_profiles(df, buf, VC_SIZE_MAX_PROFILES, err); /* against the design's folder */
        if (n < 0)
            return err->status;
        for (int k = 0; k < n; k++)
            list[k] = buf[k];
    }
    if (n == 0)
        return vc_error_set(err, VC_ERR_INPUT, df->path, 0,
                            "no profiles: give --profile or set optim.profiles");
    double weights[VC_SIZE_MAX_PROFILES];
    for (int k = 0; k < VC_SIZE_MAX_PROFILES; k++)
        weights[k] = 1;
    if (df->d.optim.objective == VC_OBJ_WEIGHTED) {
        char wb[VC_DESIGN_STR];
        snprintf(wb, sizeof wb, "%s", df->d.optim.weights);
        int k = 0;
        for (char *tok = strtok(wb, ","); tok && k < VC_SIZE_MAX_PROFILES; tok = strtok(NULL, ","), k++) {
            char *end;
            weights[k] = strtod(tok, &end);
            if (end == tok || !(weights[k] >= 0))
                return vc_error_set(err, VC_ERR_INPUT, df->path, 0,
                                    "optim.weights: '%s' is not a non-negative number", tok);
        }
        if (k != n)
            return vc_error_set(err, VC_ERR_INPUT, df->path, 0,
                                "optim.weights has %d values for %d profiles", k, n);
    }
    for (int k = 0; k < n; k++) {
        vc_status st = vc_device_get_profile(list[k], df->d.files.action, &ss->prof[k], err);
        if (st != VC_OK)
            return st;
        ss->np = k + 1;
        const char *base = strrchr(list[k], '/');
        snprintf(ss->names[k], sizeof ss->names[k], "%s", base ? base + 1 : list[k]);
        char *dot = strstr(ss->names[k], ".csv");
        if (dot)
            *dot = '\0';
        vc_profile *p = ss->prof[k];
        ss->sp[k] = (vc_sizing_profile){ss->names[k], p->n, p->t_s, p->F_N, p->a_m_per_s2,
                                        p->v_m_per_s, weights[k]};
    }
    return VC_OK;
}

/* ---- sweep ---- */

enum { SW_NCOL = VC_SIZE_SWEEP_COLS, SW_FEM = VC_SIZE_SWEEP_FEM_COLS };

static vc_status size_sweep_plot(const char *path, const vc_sweep *sw, const double *rows,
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
            x[i] = vc_sweep_display(sw, rows[i * SW_NCOL]);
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

static vc_status size_sweep_csv(const char *path, const vc_sweep *sw, const double *rows,
                                const double *fem, int n, vc_error *err)
{
    char colname[200];
    vc_sweep_column(sw, colname, (int)sizeof colname);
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
static vc_status size_point_fem(const vc_design *d, const session *ss, const vc_size_opts *o,
                                double *row, vc_error *err)
{
    vc_size_fem_result *fr = malloc(sizeof *fr);
    if (!fr)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = vc_size_fem_session(d, ss, o, NULL, fr, err);
    if (st == VC_OK) {
        double q[SW_FEM] = {fr->fem.h_b_m, fr->fem.l_b_m, fr->E_centre_total_J, fr->E_stroke_total_J,
                            fr->fem.kf_ratio, fr->kkt_residual, (double)fr->fem_solves, fr->converged};
        memcpy(row, q, sizeof q);
    }
    free(fr);
    return st;
}

vc_status vc_size_sweep(vc_design_file *df, const vc_size_opts *o, const char *const *profiles,
                        int n_profiles, const vc_sweep *sw, int set_index, const char *csv,
                        const char *plot, vc_size_sweep_result *r, vc_error *err)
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
        double v = vc_sweep_value(sw, i);
        st = vc_design_set_value(df, sw->index, v, set_index, err);
        if (st == VC_OK && ss.np == 0) /* the profiles are not numeric keys: load them once */
            st = vc_size_profiles(&ss, df, profiles, n_profiles, err);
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
    if (st == VC_OK && plot)
        st = size_sweep_plot(plot, sw, r->rows, r->fem, r->n, err);
    return st;
}

void vc_size_sweep_free(vc_size_sweep_result *r)
{
    free(r->rows);
    free(r->fem);
    r->fem = NULL;
    r->rows = NULL;
    r->n = 0;
}

/* ---- Pareto front ---- */

static vc_status pareto_outputs(const vc_size_pareto_result *pr, const char *csv, const char *plot,
                                vc_error *err)
{
    enum { NC = 5 };
    int nok = 0;
    double *rows = malloc((size_t)(pr->n > 0 ? pr->n : 1) * NC * sizeof *rows);
    double *x = malloc((size_t)(pr->n > 0 ? pr->n : 1) * sizeof *x);
    double *y = malloc((size_t)(pr->n > 0 ? pr->n : 1) * sizeof *y);
    vc_status st = rows && x && y ? VC_OK : vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; st == VC_OK && i < pr->n; i++) {
        const vc_size_pareto_point *p = &pr->pt[i];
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

vc_status vc_size_pareto(const vc_design *d, const vc_size_result *r, int n, const char *csv,
                         const char *plot, vc_size_pareto_result *pr, vc_error *err)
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
        vc_size_pareto_point *p = &pr->pt[i];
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

void vc_size_pareto_free(vc_size_pareto_result *pr)
{
    free(pr->pt);
    pr->pt = NULL;
    pr->n = 0;
}