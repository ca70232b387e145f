/* app_size.c - the presizing of paper 2.5.1 (Table 1) with Ipopt and NLopt, the turns
 * and wire choice of 2.6, sweeps (the design varied in memory) and the Pareto front. */
#define _DEFAULT_SOURCE /* realpath */
#include <limits.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "core/consts.h"
#include "core/csv.h"
#include "core/fileio.h"
#include "plot/plot.h"
#include "core/units.h"

/* Everything loaded for one sizing session. */
typedef vc_app_size_session session;

static void session_free(session *ss)
{
    for (int k = 0; k < ss->np; k++)
        vc_profile_free(&ss->prof[k]);
    ss->np = 0;
}

static vc_status load_profiles(session *ss, const vc_design_file *df, const vc_app_size_opts *o,
                               vc_error *err)
{
    const char *list[VC_APP_SIZE_MAX_PROFILES];
    int n = 0;
    char buf[VC_APP_SIZE_MAX_PROFILES][VC_PATH_MAX];
    if (o->n_profiles > 0) {
        for (int k = 0; k < o->n_profiles; k++)
            list[n++] = o->profiles[k];
    } else {
        n = vc_design_profiles(df, buf, VC_APP_SIZE_MAX_PROFILES, err); /* against the design's folder */
        if (n < 0)
            return err->status;
        for (int k = 0; k < n; k++)
            list[k] = buf[k];
    }
    if (n == 0)
        return vc_error_set(err, VC_ERR_INPUT, df->path, 0,
                            "no profiles: give --profile or set optim.profiles");
    double weights[VC_APP_SIZE_MAX_PROFILES];
    for (int k = 0; k < VC_APP_SIZE_MAX_PROFILES; k++)
        weights[k] = 1;
    if (df->d.optim.objective == VC_OBJ_WEIGHTED) {
        char wb[VC_DESIGN_STR];
        snprintf(wb, sizeof wb, "%s", df->d.optim.weights);
        int k = 0;
        for (char *tok = strtok(wb, ","); tok && k < VC_APP_SIZE_MAX_PROFILES; tok = strtok(NULL, ","), k++) {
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
        vc_status st = vc_app_get_profile(list[k], df->d.files.action, &ss->prof[k], err);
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

/* One optimum with the figures the size JSON reports. */
typedef vc_app_size_optimum optimum;

static void solve_opts_from_design(const vc_design *d, vc_solve_opts *o)
{
    vc_solve_opts_default(o);
    o->xtol_rel = d->optim.xtol;
    o->max_eval = d->optim.max_eval;
    o->seed = (unsigned)d->optim.seed;
    o->global = (vc_global_kind)d->optim.global; /* one list: core/choices.h */
    o->local = (vc_local_kind)d->optim.local;
}

/* The round winding at (height, depth) with whole turns from the fill, its circuit's
 * Bl; zeros where the winding holds no whole turn. */
static void round_whole_turns(const vc_design *d, double H, double depth, vc_actuator *a)
{
    memset(a, 0, sizeof *a);
    vc_design dd = *d;
    dd.coil.turns = 0;
    vc_actuator_round w;
    vc_actuator_round_circuit c;
    if (vc_actuator_round_eval(&dd, depth, H, 0, &w, NULL, NULL, NULL) != VC_OK ||
        vc_actuator_round_circuit_eval(&dd, depth, H, &w, NULL, NULL, &c, NULL, NULL, NULL) != VC_OK)
        return;
    a->N = w.N;
    a->R_ohm = w.R_ohm;
    a->Kf_N_per_A = c.Bl_N_per_A;
    a->A_wire_m2 = w.A_wire_m2;
    a->mass_kg = w.mass_kg;
    a->B_T = c.B_gap_T;
}

static vc_status run_solver(vc_sizing *s, const vc_design *d, vc_solver_kind k, optimum *out,
                            vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_solve_opts o;
    solve_opts_from_design(d, &o);
    double z0[3];
    if (vc_sizing_is_round(s))
        vc_sizing_start(s, d->round.coil_height_m, d->round.coil_depth_m, z0);
    else
        vc_sizing_start(s, d->coil.height_m, d->coil.thickness_m, z0);
    vc_status st = vc_sizing_solve(s, k, &o, z0, &out->r, err);
    if (st != VC_OK)
        return st;
    if (vc_sizing_is_round(s) && k == VC_SOLVER_IPOPT) {
        /* the round E_j has a second local minimum: the linkage model's slope steps up
         * where the top-fringe paths start to be linked (docs/round.md, "Sizing"), so
         * Ipopt, a local solver, also starts from the box's two upper-height corners
         * and keeps the best feasible end (NLopt's global stage finds it alone) */
        double lo[3], hi[3];
        vc_sizing_bounds(s, lo, hi);
        double starts[2][2] = {{hi[0], hi[1]}, {hi[0], lo[1]}};
        for (int q = 0; q < 2; q++) {
            double z1[3] = {starts[q][0], starts[q][1], z0[2]};
            vc_solve_result r1;
            memset(&r1, 0, sizeof r1);
            st = vc_sizing_solve(s, k, &o, z1, &r1, err);
            if (st != VC_OK) {
                vc_solve_result_clear(&out->r);
                return st;
            }
            long ev = out->r.evaluations + r1.evaluations;
            int better = r1.max_violation <= 1e-6 && (out->r.max_violation > 1e-6 || r1.f < out->r.f);
            if (better) {
                vc_solve_result_clear(&out->r);
                out->r = r1;
            } else {
                vc_solve_result_clear(&r1);
            }
            out->r.evaluations = ev;
        }
    }
    st = vc_sizing_point_eval(s, out->r.z[0] * 1e-3, out->r.z[1] * 1e-3, &out->pt, err);
    if (st != VC_OK)
        return st;
    if (vc_sizing_is_round(s)) { /* whole turns of the design's wire (as the FEM winds) */
        round_whole_turns(d, out->pt.h_b_m, out->pt.l_b_m, &out->act_n);
        out->ok = 1;
        return VC_OK;
    }
    vc_actuator_params p;
    vc_actuator_params_from_design(d, &p, NULL, NULL);
    p.turns = 0;
    p.turns_floor = 1;
    if (vc_actuator_eval(&p, out->pt.h_b_m, out->pt.l_b_m, &out->act_n, NULL, NULL, err) != VC_OK)
        memset(&out->act_n, 0, sizeof out->act_n);
    out->ok = 1;
    return VC_OK;
}

static cJSON *optimum_json(const vc_sizing *s, const optimum *o, int profile)
{
    cJSON *j = cJSON_CreateObject();
    const vc_sizing_point *pt = &o->pt;
    int round = vc_sizing_is_round(s);
    if (round) { /* the round coil's variables */
        vc_app_json_num(j, "height_m", pt->h_b_m);
        vc_app_json_num(j, "depth_m", pt->l_b_m);
    } else {
        vc_app_json_num(j, "h_b_m", pt->h_b_m);
        vc_app_json_num(j, "l_b_m", pt->l_b_m);
        vc_app_json_num(j, "D_m", pt->act.D_m);
    }
    if (profile >= 0) {
        vc_app_json_num(j, "E_j_J", pt->E_j_J[profile]);
        vc_app_json_num(j, "P_j_mean_W", pt->P_j_mean_W[profile]);
        vc_app_json_num(j, "j_rms_A_per_mm2", pt->j_rms_A_per_m2[profile] * 1e-6);
        vc_app_json_num(j, "j_peak_A_per_mm2", pt->j_peak_A_per_m2[profile] * 1e-6);
    } else {
        vc_app_json_num(j, "E_j_J", pt->E_total_J);
        cJSON *per = cJSON_AddObjectToObject(j, "E_j_per_profile_J");
        for (int k = 0; k < vc_sizing_n_profiles(s); k++)
            vc_app_json_num(per, vc_sizing_profile_name(s, k), pt->E_j_J[k]);
    }
    vc_app_json_num(j, "mass_kg", pt->act.mass_kg);
    vc_app_json_num(j, "R_ohm", o->act_n.R_ohm);
    vc_app_json_num(j, "Kf_N_per_A", o->act_n.Kf_N_per_A);
    vc_app_json_num(j, "B_gap_T", pt->act.B_T);
    vc_app_json_num(j, "N_turns", o->act_n.N);
    vc_app_json_num(j, "wire_d_m", o->act_n.A_wire_m2 > 0 ? sqrt(4 * o->act_n.A_wire_m2 / VC_PI) : 0);
    cJSON *act = cJSON_AddArrayToObject(j, "active_constraints");
    for (int i = 0; i < vc_sizing_n_cons(s); i++) {
        if (o->r.c[i] > -1e-6) {
            cJSON *a = cJSON_CreateObject();
            cJSON_AddStringToObject(a, "name", vc_sizing_con_name(s, i));
            vc_app_json_num(a, "value", o->r.c[i]);
            vc_app_json_num(a, "multiplier", o->r.lambda[i]);
            cJSON_AddItemToArray(act, a);
        }
    }
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    cJSON *bnd = cJSON_AddArrayToObject(j, "active_bounds");
    const char *vn[2] = {"h_b", "l_b"};
    if (round) {
        vn[0] = "height";
        vn[1] = "depth";
    }
    for (int v = 0; v < 2; v++) {
        double tol = 1e-7 * (hi[v] - lo[v]);
        if (round && o->r.z[v] - lo[v] < tol)
            cJSON_AddItemToArray(bnd, cJSON_CreateString(v == 0 ? "height >= 1 mm" : "depth >= its minimum"));
        else if (o->r.z[v] - lo[v] < tol)
            cJSON_AddItemToArray(bnd, cJSON_CreateString(v == 0 ? "h_b >= optim.h_b_min" : "l_b >= optim.l_b_min"));
        else if (hi[v] - o->r.z[v] < tol)
            cJSON_AddItemToArray(bnd, cJSON_CreateString(vn[v]));
    }
    cJSON_AddNumberToObject(j, "evaluations", (double)o->r.evaluations);
    if (o->r.solver == VC_SOLVER_NLOPT)
        cJSON_AddNumberToObject(j, "global_evaluations", (double)o->r.global_evaluations);
    cJSON_AddBoolToObject(j, "converged", o->r.converged);
    cJSON_AddStringToObject(j, "status", o->r.status_msg);
    vc_app_json_num(j, "kkt_residual", o->r.kkt_residual);
    vc_app_json_num(j, "max_violation", o->r.max_violation);
    vc_app_json_num(j, "time_s", o->r.time_s);
    return j;
}

static void print_optimum(FILE *fp, const char *label, const vc_sizing *s, const optimum *o,
                          int profile)
{
    const vc_sizing_point *pt = &o->pt;
    double E = profile >= 0 ? pt->E_j_J[profile] : pt->E_total_J;
    double P = profile >= 0 ? pt->P_j_mean_W[profile] : (double)NAN;
    if (vc_sizing_is_round(s))
        fprintf(fp, "  %-22s %-6s height %7.3f mm  depth %6.3f mm  Bl %.4g N/A  E_j %.5g J", label,
                vc_solver_kind_str(o->r.solver), pt->h_b_m * 1e3, pt->l_b_m * 1e3,
                pt->act.Kf_N_per_A, E);
    else
        fprintf(fp, "  %-22s %-6s h_b %7.3f mm  l_b %6.3f mm  D %5.3f mm  E_j %.5g J", label,
                vc_solver_kind_str(o->r.solver), pt->h_b_m * 1e3, pt->l_b_m * 1e3, pt->act.D_m * 1e3, E);
    if (profile >= 0)
        fprintf(fp, "  P_j %.4g W", P);
    fprintf(fp, "  m %.4g g  %ld evals%s%s%s\n", pt->act.mass_kg * 1e3, o->r.evaluations,
            o->r.converged ? "" : "  NOT CONVERGED (", o->r.converged ? "" : vc_solve_outcome_str(o->r.outcome),
            o->r.converged ? "" : ")");
    char act[512] = "";
    for (int i = 0; i < vc_sizing_n_cons(s); i++)
        if (o->r.c[i] > -1e-6) {
            size_t u = strlen(act);
            snprintf(act + u, sizeof act - u, "%s%s (lambda %.3g)", u ? ", " : "",
                     vc_sizing_con_name(s, i), o->r.lambda[i]);
        }
    fprintf(fp, "  %-22s        active: %s; KKT residual %.2g; %s\n", "", act[0] ? act : "none",
            o->r.kkt_residual, o->r.status_msg);
}

/* The violated limits of an infeasible result, named for the message. */
static void violated(const vc_sizing *s, const optimum *o, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < vc_sizing_n_cons(s); i++)
        if (o->r.c[i] > 1e-6) {
            size_t u = strlen(buf);
            /* the width row is in millimetres, the others relative to their limit */
            if (strcmp(vc_sizing_con_name(s, i), "width") == 0)
                snprintf(buf + u, size - u, "%swidth budget exceeded by %.3g mm (l_b at its minimum, "
                         "magnets at limits.magnet_min_thickness)", u ? ", " : "", o->r.c[i]);
            else
                snprintf(buf + u, size - u, "%s%s exceeded by %.3g %%", u ? ", " : "",
                         vc_sizing_con_name(s, i), 100 * o->r.c[i]);
        }
}

/* Solve one problem with the chosen solvers; fills opt[0] (ipopt) / opt[1] (nlopt). */
static vc_status solve_problem(vc_sizing *s, const vc_design *d, int which, optimum opt[2],
                               vc_error *err)
{
    memset(opt, 0, 2 * sizeof *opt);
    if (which == 1 || which == 2) {
        vc_status st = run_solver(s, d, VC_SOLVER_IPOPT, &opt[0], err);
        if (st != VC_OK)
            return st;
    }
    if (which == 0 || which == 2) {
        vc_status st = run_solver(s, d, VC_SOLVER_NLOPT, &opt[1], err);
        if (st != VC_OK) {
            vc_solve_result_clear(&opt[0].r); /* a failed problem owns nothing */
            return st;
        }
    }
    return VC_OK;
}

static void clear_opts(optimum opt[2])
{
    vc_solve_result_clear(&opt[0].r);
    vc_solve_result_clear(&opt[1].r);
}

static const optimum *first_ok(const optimum opt[2])
{
    return opt[0].ok ? &opt[0] : &opt[1];
}

/* The optima as segments appended to seg from ns (returns the new count): Ipopt a
 * cross, NLopt a plus, the FEM-in-the-loop optimum (--field fem) a square. */
static int mark_optima(double *seg, int ns, const optimum opt[2], const vc_sizing_point *fem_opt,
                       const double lo[3], const double hi[3])
{
    for (int k = 0; k < 2; k++) {
        if (!opt[k].ok)
            continue;
        double l = opt[k].pt.l_b_m, h = opt[k].pt.h_b_m, dl = 0.02 * (hi[1] - lo[1]) * 1e-3,
               dh = 0.02 * (hi[0] - lo[0]) * 1e-3;
        if (k == 1) { /* NLopt: a plus, Ipopt: a cross */
            double a1[4] = {l - dl, h, l + dl, h}, a2[4] = {l, h - dh, l, h + dh};
            memcpy(&seg[4 * ns++], a1, sizeof a1);
            memcpy(&seg[4 * ns++], a2, sizeof a2);
        } else {
            double a1[4] = {l - dl, h - dh, l + dl, h + dh}, a2[4] = {l - dl, h + dh, l + dl, h - dh};
            memcpy(&seg[4 * ns++], a1, sizeof a1);
            memcpy(&seg[4 * ns++], a2, sizeof a2);
        }
    }
    if (fem_opt) {
        double l = fem_opt->l_b_m, h = fem_opt->h_b_m, dl = 0.018 * (hi[1] - lo[1]) * 1e-3,
               dh = 0.018 * (hi[0] - lo[0]) * 1e-3;
        const double sq[4][4] = {{l - dl, h - dh, l + dl, h - dh}, {l + dl, h - dh, l + dl, h + dh},
                                 {l + dl, h + dh, l - dl, h + dh}, {l - dl, h + dh, l - dl, h - dh}};
        memcpy(&seg[4 * ns], sq, sizeof sq);
        ns += 4;
    }
    return ns;
}

/* E_j over the (h_b, l_b) box, the width and mass boundaries, both optima. */
static vc_status plot_map(const char *path, const vc_sizing *s, const vc_actuator_params *p,
                          const vc_sizing_limits *lim, const optimum opt[2],
                          const vc_sizing_point *fem_opt, vc_error *err)
{
    enum { NX = 240, NY = 240 }; /* fine enough that the blank region's edge follows the limit */
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    double *val = malloc(NX * NY * sizeof *val);
    double *seg = malloc(2000 * 4 * sizeof *seg);
    if (!val || !seg) {
        free(val);
        free(seg);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    /* width boundary: 2 D + l_b + 2 g = w with D at its minimum (or fixed) */
    double D = p->magnet_thickness_m > 0 ? p->magnet_thickness_m : lim->magnet_min_m;
    double lw = p->width_m - 2 * p->clearance_m - 2 * D;
    /* x: l_b (mm), y: h_b (mm); the field is log10 E_j so the valley shows, drawn over
     * the feasible region only (heavier than m_max or wider than the key: blank) */
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double l = (lo[1] + (hi[1] - lo[1]) * i / (NX - 1)) * 1e-3;
            double h = (lo[0] + (hi[0] - lo[0]) * j / (NY - 1)) * 1e-3;
            vc_sizing_point pt;
            int ok = vc_sizing_point_eval(s, h, l, &pt, NULL) == VC_OK && pt.E_total_J > 0 &&
                     !(pt.act.mass_kg > lim->mass_max_kg) && !(l > lw);
            val[j * NX + i] = ok ? log10(pt.E_total_J) : (double)NAN;
        }
    int ns = 0;
    /* mass boundary: for each l_b, the h_b where m = m_max (bisection) */
    double prev_l = NAN, prev_h = NAN;
    for (int i = 0; i < 200; i++) {
        double l = (lo[1] + (hi[1] - lo[1]) * i / 199.0) * 1e-3;
        double a = lo[0] * 1e-3, b = hi[0] * 1e-3;
        vc_sizing_point pa, pb;
        if (vc_sizing_point_eval(s, a, l, &pa, NULL) != VC_OK || vc_sizing_point_eval(s, b, l, &pb, NULL) != VC_OK)
            continue;
        double h = NAN;
        if ((pa.act.mass_kg - lim->mass_max_kg) * (pb.act.mass_kg - lim->mass_max_kg) < 0) {
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (a + b);
                vc_sizing_point pm;
                vc_sizing_point_eval(s, mid, l, &pm, NULL);
                if ((pm.act.mass_kg - lim->mass_max_kg) * (pa.act.mass_kg - lim->mass_max_kg) > 0)
                    a = mid;
                else
                    b = mid;
            }
            h = 0.5 * (a + b);
        }
        if (isfinite(h) && isfinite(prev_h)) {
            double *q = &seg[4 * ns++];
            q[0] = prev_l;
            q[1] = prev_h;
            q[2] = l;
            q[3] = h;
        }
        prev_l = l;
        prev_h = h;
    }
    if (lw > lo[1] * 1e-3 && lw < hi[1] * 1e-3) {
        double *q = &seg[4 * ns++];
        q[0] = lw;
        q[1] = lo[0] * 1e-3;
        q[2] = lw;
        q[3] = hi[0] * 1e-3;
    }
    ns = mark_optima(seg, ns, opt, fem_opt, lo, hi);
    vc_field_plot fp = {.nx = NX, .ny = NY, .x0 = lo[1] * 1e-3, .x1 = hi[1] * 1e-3,
                        .y0 = lo[0] * 1e-3, .y1 = hi[0] * 1e-3, .value = val, .contour = val,
                        .n_contours = 16, .seg = seg, .n_seg = ns, .axis_scale = 1e3,
                        .axis_unit = "mm", .bar_label = "log10 E_j (J)",
                        .title = fem_opt ? "E_j of the feasible coils (limits red): x Ipopt, + NLopt, square FEM"
                                : "E_j of the feasible coils (limits red): x Ipopt, + NLopt",
                        .width_px = 900, .height_px = 800, .xlabel = "l_b", .ylabel = "h_b",
                        .free_aspect = 1, .seg_color = 2, .seg_width = 2.0};
    vc_status st = vc_plot_field(path, &fp, err);
    free(val);
    free(seg);
    return st;
}

/* Convergence: the best feasible E_j's relative gap to the better final optimum. */
static vc_status plot_history(const char *path, const optimum opt[2], vc_error *err)
{
    vc_series sr[2];
    int n = 0;
    double *xs[2] = {NULL, NULL}, *ys[2] = {NULL, NULL};
    double Estar = INFINITY;
    for (int k = 0; k < 2; k++)
        if (opt[k].ok)
            Estar = fmin(Estar, opt[k].pt.E_total_J);
    for (int k = 0; k < 2; k++) {
        int m = opt[k].r.n_hist;
        if (!opt[k].ok || m < 1)
            continue;
        xs[k] = malloc((size_t)m * sizeof(double));
        ys[k] = malloc((size_t)m * sizeof(double));
        if (!xs[k] || !ys[k])
            continue;
        for (int i = 0; i < m; i++) {
            xs[k][i] = i + 1;
            ys[k][i] = (opt[k].r.hist_f[i] - Estar) / Estar; /* <= 0 values are skipped on a log axis */
        }
        sr[n++] = (vc_series){k == 0 ? "Ipopt" : "NLopt (global, then local)", xs[k], ys[k], m,
                              VC_LINE_SOLID, 2 + k};
    }
    vc_panel p = {"(E_j - E_j*) / E_j*", sr, n, 1};
    vc_figure f = {"Convergence of the sizing: best feasible point so far", "objective evaluations",
                   1000, 500, 1};
    vc_status st = n > 0 ? vc_plot_panels(path, &f, &p, 1, err) : VC_OK;
    for (int k = 0; k < 2; k++) {
        free(xs[k]);
        free(ys[k]);
    }
    return st;
}

/* Each profile alone (Table 1), then all together; stops at an infeasible problem. */
static vc_status solve_runs(const vc_design *d, const vc_app_size_opts *o, vc_app_size_result *r,
                            vc_error *err)
{
    int np = r->ss.np, n_runs = np > 1 ? np + 1 : 1;
    for (int k = 0; k < n_runs; k++) {
        vc_app_size_run *run = &r->run[k];
        run->combined = k == np;
        run->name = run->combined ? "all" : r->ss.names[k];
        vc_status st = r->round ? vc_sizing_new_round(d, run->combined ? r->ss.sp : &r->ss.sp[k],
                                                      run->combined ? np : 1, &r->lim, &run->s, err)
                                : vc_sizing_new(&r->p, run->combined ? r->ss.sp : &r->ss.sp[k],
                                                run->combined ? np : 1, &r->lim, &run->s, err);
        if (st == VC_ERR_CHECK) {
            r->infeasible = 1;
            snprintf(r->why, sizeof r->why, "%s", err->msg);
            return VC_OK;
        }
        if (st == VC_OK)
            st = solve_problem(run->s, d, o->optimizer, run->opt, err);
        if (st != VC_OK) {
            clear_opts(run->opt);
            vc_sizing_free(&run->s);
            return st;
        }
        r->n_runs = k + 1;
        for (int q = 0; q < 2; q++)
            if (run->opt[q].ok && run->opt[q].r.outcome == VC_SOLVE_INFEASIBLE) {
                r->infeasible = 1;
                violated(run->s, &run->opt[q], r->why, sizeof r->why);
            }
    }
    return VC_OK;
}

/* Turns and wire at the final optimum against all profiles (paper 2.6), and the
 * design's own coil when it sets coil.turns (the paper's case: 0.33 mm, 218). */
static vc_status choose_wire(const vc_design *d, vc_app_size_result *r, vc_error *err)
{
    vc_sizing *s = r->run[r->n_runs - 1].s;
    r->V_max_V = d->limits.voltage_peak_max_V > 0 ? d->limits.voltage_peak_max_V : d->drive.supply_V;
    r->I_max_A = d->limits.current_peak_max_A > 0 ? d->limits.current_peak_max_A : d->drive.current_max_A;
    vc_wire_table wt;
    vc_status st = vc_wire_table_load(d->files.wire, &wt, err); /* resolved at load */
    if (st != VC_OK)
        return st;
    st = vc_wire_choose(s, r->best->pt.h_b_m, r->best->pt.l_b_m, &wt, r->V_max_V, r->I_max_A,
                        d->optim.wire_fill_min, &r->wire, err);
    vc_wire_table_clear(&wt);
    if (st != VC_OK && st != VC_ERR_CHECK)
        return st;
    r->have_wire = 1;
    if (st == VC_ERR_CHECK)
        snprintf(r->wire_warning, sizeof r->wire_warning, "%s", err->msg);
    if (d->coil.turns <= 0)
        return VC_OK;
    r->coil_h_m = d->coil.height_m;
    r->coil_l_m = d->coil.thickness_m;
    r->coil_wire_d_m = d->coil.wire_diameter_m;
    r->coil_turns = d->coil.turns;
    st = vc_wire_eval(s, d->coil.height_m, d->coil.thickness_m, d->coil.wire_diameter_m,
                      d->coil.wire_diameter_m, d->coil.turns, r->V_max_V, r->I_max_A, 0,
                      &r->design_coil, err);
    r->have_design_coil = st == VC_OK;
    return st;
}

/* The FEM in the loop (size_fem.h) on the session's profiles into out. */
static vc_status fem_sizing(const vc_design *d, const session *ss, const vc_app_size_opts *o,
                            const vc_sizing_point *start, vc_size_fem_result *out, vc_error *err)
{
    vc_size_fem_opts fo;
    vc_size_fem_opts_default(&fo);
    if (start) { /* round: from the analytic optimum solve_runs found (two starts) */
        fo.start_h_m = start->h_b_m;
        fo.start_l_m = start->l_b_m;
        fo.stroke_points = 0;
    }
    fo.log = o->log;
    fo.log_user = o->log_user;
    const vc_profile *prof[VC_APP_SIZE_MAX_PROFILES];
    const char *names[VC_APP_SIZE_MAX_PROFILES];
    for (int k = 0; k < ss->np; k++) {
        prof[k] = ss->prof[k];
        names[k] = ss->names[k];
    }
    vc_size_fem *sf = NULL;
    vc_status st = vc_size_fem_new(d, prof, names, ss->np, &fo, &sf, err);
    if (st == VC_OK)
        st = vc_size_fem_run(sf, out, err);
    vc_size_fem_free(&sf);
    return st;
}

/* The FEM in the loop from the same profiles, after the analytic sizing. */
static vc_status size_fem(const vc_design *d, const vc_app_size_opts *o, vc_app_size_result *r,
                          vc_error *err)
{
    r->fem = calloc(1, sizeof *r->fem);
    if (!r->fem)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = fem_sizing(d, &r->ss, o, r->round ? &r->best->pt : NULL, r->fem, err);
    if (st != VC_OK) {
        free(r->fem);
        r->fem = NULL;
        return st;
    }
    r->fem_failed = !r->fem->converged;
    return VC_OK;
}

/* ---- size --write ---- */

enum { SIZED_KEYS = 9 };
static const char *const SIZED_KEY[SIZED_KEYS] = {
    "coil.height", "coil.thickness", "coil.window", "coil.wire_diameter", "coil.turns",
    "magnet.thickness", "magnet.height", "iron.thickness", "iron.height"};

/* Why key k has its written value. */
static const char *sized_origin(const vc_design *d, const vc_app_size_result *r, int k)
{
    int fem = r->fem != NULL;
    switch (k) {
    case 0: return fem ? "h_b, FEM optimum" : "h_b, analytic optimum";
    case 1: return fem ? "l_b, FEM optimum" : "l_b, analytic optimum";
    case 2: return "centres the bundles on the magnets: magnet.gap + magnet.height - h_b";
    case 3: return "wire choice at the optimum for the drive";
    case 4: return "turns of the wire choice";
    case 5: return "D = (key.width - l_b - 2 clearance) / 2";
    case 6: return d->magnet.overhang_m > 0 ? "h_b + 2 stroke + 2 magnet.overhang" : "sized";
    case 7: return fem && r->fem->iron_chosen ? "thinnest within limits.iron_field_loss_max" : "sized";
    default: return "covers both magnets: 2 magnet.height + magnet.gap";
    }
}

/* Value text of key `name` from design d (display unit, round-trip digits). */
static void sized_text(const vc_design *d, int k, char *buf, size_t size)
{
    double v[SIZED_KEYS] = {d->coil.height_m, d->coil.thickness_m, d->coil.window_m,
                            d->coil.wire_diameter_m, 0, d->magnet.thickness_m, d->magnet.height_m,
                            d->iron.thickness_m, d->iron.height_m};
    if (k == 4) {
        snprintf(buf, size, "%d", d->coil.turns);
        return;
    }
    /* 1 nm (round_sized), trailing zeros dropped */
    snprintf(buf, size, "%.6f", v[k] * 1e3);
    char *e = buf + strlen(buf);
    while (e > buf && e[-1] == '0')
        *--e = '\0';
    if (e > buf && e[-1] == '.')
        *--e = '\0';
    snprintf(e, size - (size_t)(e - buf), " mm");
}

/* Edit one key of text (freed), note "ORIGIN (was OLD)". */
static char *edit_one(char *text, const char *key, const char *value, const char *origin,
                      const char *old)
{
    char note[VC_DESIGN_STR + 400];
    snprintf(note, sizeof note, "vcoil size: %s (was %s)", origin, old);
    const char *keys[1] = {key}, *values[1] = {value};
    char *t = vc_design_edit_ini(text, 1, keys, values, note);
    free(text);
    return t;
}

/* The --set overrides edited into text (freed; NULL when out of memory), so the file is
 * the design that was sized; orig is the file's design without them. */
static char *edit_sets(const vc_design_file *df, const vc_design_file *orig, char *text)
{
    for (int i = 0; i < vc_design_n_keys() && text; i++) {
        if (df->origin[i] != VC_ORIGIN_SET)
            continue;
        const vc_key *k = vc_design_key(i);
        char key[128], origin[64], old[VC_DESIGN_STR];
        snprintf(key, sizeof key, "%s.%s", k->section, k->name);
        snprintf(origin, sizeof origin, "--set #%d", df->line[i]);
        vc_design_format(orig, i, old, sizeof old);
        text = edit_one(text, key, df->text[i], origin, old);
    }
    return text;
}

/* A relative path in a written design is taken from the written file's folder, not the
 * input's: the file keys whose value is a relative path (a '/' in it; a bare name is a
 * shipped table) are written as the absolute path of the file they resolved to, so the
 * copy loads and runs wherever it lands (issue 27: run's sized copy in DIR). */
static char *edit_paths(const vc_design_file *df, const vc_design_file *orig, char *text)
{
    static const struct {
        const char *section, *name;
        size_t off; /* the resolved file in vc_design.files */
    } FILE_KEYS[] = {{"iron", "material", offsetof(vc_design, files.iron)},
                     {"wire", "table", offsetof(vc_design, files.wire)},
                     {"plant", "kfx", offsetof(vc_design, files.kfx)}};
    for (size_t k = 0; k < sizeof FILE_KEYS / sizeof FILE_KEYS[0] && text; k++) {
        int i = vc_design_find(FILE_KEYS[k].section, FILE_KEYS[k].name);
        const char *v = df->text[i], *resolved = (const char *)&df->d + FILE_KEYS[k].off;
        char abs[PATH_MAX], key[128], old[VC_DESIGN_STR];
        if (!strchr(v, '/') || v[0] == '/' || !resolved[0] || !realpath(resolved, abs) ||
            strlen(abs) >= VC_DESIGN_STR)
            continue;
        snprintf(key, sizeof key, "%s.%s", FILE_KEYS[k].section, FILE_KEYS[k].name);
        vc_design_format(orig, i, old, sizeof old);
        text = edit_one(text, key, abs, "the relative path made absolute", old);
    }
    return text;
}

/* --write's start: the input's text with the --set overrides written in (edit_sets),
 * and *orig, the file as it is without them (the old values). Refuses a design with no
 * file and an output that is the input. */
static vc_status write_begin(const vc_design_file *df, const char *path, char **text,
                             vc_design_file **orig, vc_error *err)
{
    if (!df->path[0])
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s: the design has no file to edit", path);
    if (vc_file_same(path, df->path))
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "refusing to overwrite the input design");
    size_t len = 0;
    vc_status st = vc_file_read_all(df->path, text, &len, err);
    if (st != VC_OK)
        return st;
    st = vc_design_load_data(df->path, NULL, 0, df->d.files.data, orig, err);
    if (st != VC_OK) {
        free(*text);
        *text = NULL;
        return st;
    }
    *text = edit_paths(df, *orig, edit_sets(df, *orig, *text));
    return VC_OK;
}

/* A sizing that did not converge writes no file (issue 27): its point is not an
 * optimum, and a design "sized" there would be taken for one. */
static vc_status write_allowed(const vc_app_size_result *r, const char *path, vc_error *err)
{
    if (r->best && !r->best->r.converged)
        return vc_error_set(err, VC_ERR_NUMERIC, path, 0, "not written: the sizing did not converge (%s)",
                            vc_solve_outcome_str(r->best->r.outcome));
    if (r->fem && !r->fem->converged)
        return vc_error_set(err, VC_ERR_NUMERIC, path, 0,
                            "not written: the sizing with the FEM did not converge (%s)", r->fem->status);
    return VC_OK;
}

/* --write's end: text (NULL: out of memory) written atomically to path, orig freed. */
static vc_status write_end(const vc_design_file *df, vc_design_file *orig, char *text,
                           const char *path, vc_app_size_result *r, vc_error *err)
{
    vc_design_free(&orig);
    if (!text)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    const char *inputs[1] = {df->path};
    vc_afile f;
    vc_status st = vc_afile_open(&f, path, inputs, 1, err);
    if (st == VC_OK) {
        fputs(text, f.fp);
        st = vc_afile_commit(&f, err);
    }
    free(text);
    if (st == VC_OK)
        snprintf(r->written, sizeof r->written, "%s", path);
    return st;
}

/* The round sizing's file: round.coil_height and round.coil_depth at the final optimum,
 * rounded down to 1 nm (inside the radial, height and mass rows); coil.turns as written
 * (auto: the whole turns of the fill at the new winding). */
static vc_status size_round_write(const vc_design_file *df, vc_app_size_result *r,
                                  const char *path, vc_error *err)
{
    char *text = NULL;
    vc_design_file *orig = NULL;
    vc_status st = write_allowed(r, path, err);
    if (st == VC_OK)
        st = write_begin(df, path, &text, &orig, err);
    if (st != VC_OK)
        return st;
    const char *keys[2] = {"round.coil_height", "round.coil_depth"};
    const vc_sizing_point *opt = r->fem ? &r->fem->fem.pt : &r->best->pt;
    const double now[2] = {floor(opt->h_b_m * 1e9) * 1e-9, floor(opt->l_b_m * 1e9) * 1e-9};
    const char *why[2] = {r->fem ? "height, round FEM optimum" : "height, round analytic optimum",
                          r->fem ? "depth, round FEM optimum" : "depth, round analytic optimum"};
    const char *was[2] = {"coil_height", "coil_depth"};
    for (int k = 0; k < 2 && text; k++) {
        char v[64], old[VC_DESIGN_STR];
        snprintf(v, sizeof v, "%.6f mm", now[k] * 1e3);
        vc_design_format(orig, vc_design_find("round", was[k]), old, sizeof old);
        text = edit_one(text, keys[k], v, why[k], old);
    }
    return write_end(df, orig, text, path, r, err);
}

vc_status vc_app_size_write(const vc_design_file *df, vc_app_size_result *r, const char *path,
                            vc_error *err)
{
    if (!r->have_sized)
        return vc_error_set(err, VC_ERR_CHECK, NULL, 0, "%s: the sizing has no complete result", path);
    char *text = NULL;
    vc_design_file *orig = NULL;
    vc_status st = write_allowed(r, path, err);
    if (st == VC_OK)
        st = write_begin(df, path, &text, &orig, err);
    if (st != VC_OK)
        return st;
    const vc_design *sd = &r->sized;
    for (int k = 0; k < SIZED_KEYS && text; k++) {
        const char *dot = strchr(SIZED_KEY[k], '.');
        char sec[32];
        snprintf(sec, sizeof sec, "%.*s", (int)(dot - SIZED_KEY[k]), SIZED_KEY[k]);
        int i = vc_design_find(sec, dot + 1);
        char now[64], old[VC_DESIGN_STR];
        sized_text(sd, k, now, sizeof now);
        vc_design_format(orig, i, old, sizeof old);
        char oldv[64];
        sized_text(&orig->d, k, oldv, sizeof oldv);
        /* an explicit value the sizing kept stays as written */
        if (strcmp(old, "auto") != 0 && strcmp(now, oldv) == 0)
            continue;
        text = edit_one(text, SIZED_KEY[k], now, sized_origin(&df->d, r, k), old);
    }
    return write_end(df, orig, text, path, r, err);
}

/* The round sizing's L for the voltage row: the FEM's Le at the design (coil alone,
 * iron frozen at the magnets' point) with its whole turns, scaled as N^2 by the sizing
 * (docs/round.md, "Sizing"); only when limits.voltage_peak_max is set. */
vc_status vc_app_round_inductance(const vc_design *d, vc_sizing_limits *lim, vc_error *err)
{
    if (!(d->limits.voltage_peak_max_V > 0))
        return VC_OK;
    vc_fem_round_out out;
    vc_status st = vc_fem_round_solve(d, 0, 0, 0, &out, err);
    if (st != VC_OK) {
        vc_error_prefix(err, "the coil's L for limits.voltage_peak_max: ");
        return st;
    }
    lim->round_L0_H = out.L_incremental_H; /* dpsi/di at rest, 0 A */
    lim->round_L0_turns = out.turns;
    return VC_OK;
}

/* The round coil's sizing (docs/round.md, "Sizing"): the analytic winding and circuit,
 * then with --field fem the FEM in the loop from that optimum (size_fem.h, Bl per turn
 * from the round FEM); the plots are refused rather than given flat numbers; no wire
 * choice (the design's wire is kept). */
static vc_status size_round(const vc_design_file *df, const vc_app_size_opts *o,
                            vc_app_size_result *r, vc_error *err)
{
    const vc_design *d = &df->d;
    r->round = 1;
    r->field = o->field_set ? o->field : d->optim.field;
    if ((o->plot && vc_device_supports(d->actuator.kind, "size --plot", err) != VC_OK) ||
        (o->history && vc_device_supports(d->actuator.kind, "size --history", err) != VC_OK))
        return err->status;
    vc_status st = vc_app_round_geom_check(d, err); /* what the FEM would refuse, before sizing */
    if (st == VC_OK)
        st = load_profiles(&r->ss, df, o, err);
    if (st != VC_OK)
        return st;
    vc_sizing_limits_from_design(d, &r->lim);
    if ((st = vc_app_round_inductance(d, &r->lim, err)) != VC_OK)
        return st;
    r->width_m = 2 * d->round.cup_radius_m; /* the outer diameter the cup keeps */
    if ((st = solve_runs(d, o, r, err)) != VC_OK || r->infeasible)
        return st;
    r->best = first_ok(r->run[r->n_runs - 1].opt);
    r->coil_h_m = d->round.coil_height_m;
    r->coil_l_m = d->round.coil_depth_m;
    if (r->field == VC_FIELD_FEM && (st = size_fem(d, o, r, err)) != VC_OK)
        return st;
    if (r->fem_failed && r->fem->fem.max_violation > 1e-6) {
        r->infeasible = 1;
        snprintf(r->why, sizeof r->why, "with the FEM's Bl: %s", r->fem->status);
        return VC_OK;
    }
    r->complete = 1;
    return o->write ? size_round_write(df, r, o->write, err) : VC_OK;
}

vc_status vc_app_size(const vc_design_file *df, const vc_app_size_opts *o, vc_app_size_result *r,
                      vc_error *err)
{
    memset(r, 0, sizeof *r);
    const vc_design *d = &df->d;
    vc_error ek; /* the flat presizing problem, else the round winding (device.h) */
    if (vc_device_supports(d->actuator.kind, "flat presizing", &ek) != VC_OK)
        return size_round(df, o, r, err);
    vc_status st = load_profiles(&r->ss, df, o, err);
    if (st != VC_OK)
        return st;
    vc_actuator_params_from_design(d, &r->p, NULL, NULL);
    vc_sizing_limits_from_design(d, &r->lim);
    r->width_m = d->key.width_m;
    if ((st = solve_runs(d, o, r, err)) != VC_OK || r->infeasible)
        return st;
    vc_app_size_run *last = &r->run[r->n_runs - 1];
    r->best = first_ok(last->opt);
    if ((st = choose_wire(d, r, err)) != VC_OK)
        return st;
    r->field = o->field_set ? o->field : d->optim.field;
    if (r->field == VC_FIELD_FEM && (st = size_fem(d, o, r, err)) != VC_OK)
        return st;
    if (r->fem_failed && r->fem->fem.max_violation > 1e-6) {
        r->infeasible = 1;
        snprintf(r->why, sizeof r->why, "with the FEM's Kf: %s", r->fem->status);
        return VC_OK;
    }
    r->complete = 1;
    if ((st = vc_app_size_sized(d, r, &r->sized, err)) != VC_OK)
        return st;
    r->have_sized = 1;
    if (o->plot)
        st = plot_map(o->plot, last->s, &r->p, &r->lim, last->opt, r->fem ? &r->fem->fem.pt : NULL,
                      err);
    if (st == VC_OK && o->history)
        st = plot_history(o->history, last->opt, err);
    if (st == VC_OK && o->write)
        st = vc_app_size_write(df, r, o->write, err);
    return st;
}

/* The written file holds lengths to 1 nm: h_b and l_b rounded down (inside the mass
 * and underhang limits), D down from the rounded l_b (inside the width budget, which
 * vc_design_check holds to 1e-12), the magnet height up from the rounded h_b, the
 * window from the rounded values, so the file is feasible as read back. */
static double nm_down(double v)
{
    return floor(v * 1e9 + 1e-6) * 1e-9;
}

static double nm_up(double v)
{
    return ceil(v * 1e9 - 1e-6) * 1e-9;
}

static void round_sized(const vc_design *d, vc_design *out)
{
    /* the stroke to 1 um: the mesher needs the magnet's and the displaced coil's ends
     * either coincident or well apart (1 nm apart at a 6 mm stroke sample it refines
     * without end) */
    /* vc_actuator_layout_magnet_height solved for the stroke */
    double stroke = round(((out->magnet.height_m - out->coil.height_m) / 2 - d->magnet.overhang_m) * 1e6) * 1e-6;
    out->coil.height_m = nm_down(out->coil.height_m);
    out->coil.thickness_m = nm_down(out->coil.thickness_m);
    out->coil.wire_diameter_m = round(out->coil.wire_diameter_m * 1e9) * 1e-9;
    out->magnet.thickness_m =
        nm_down((d->key.width_m - out->coil.thickness_m - 2 * d->coil.clearance_m) / 2);
    if (d->magnet.height_m == 0 && d->magnet.overhang_m > 0) {
        out->magnet.height_m = nm_up(
            vc_actuator_layout_magnet_height(out->coil.height_m, stroke, d->magnet.overhang_m));
        out->iron.height_m = nm_up(vc_actuator_layout_iron_height(d->magnet.gap_m, out->magnet.height_m));
        out->coil.window_m =
            vc_actuator_layout_window(d->magnet.gap_m, out->magnet.height_m, out->coil.height_m);
    } else {
        out->magnet.height_m = nm_up(out->magnet.height_m);
        out->iron.height_m = nm_up(out->iron.height_m);
        out->coil.window_m = round(out->coil.window_m * 1e9) * 1e-9;
    }
    out->iron.thickness_m = round(out->iron.thickness_m * 1e9) * 1e-9;
}

vc_status vc_app_size_sized(const vc_design *d, const vc_app_size_result *r, vc_design *out,
                            vc_error *err)
{
    if (r->fem) {
        *out = *d;
        vc_size_fem_apply(r->fem, out);
        round_sized(d, out);
        return VC_OK;
    }
    vc_status st = vc_app_size_design(d, r, out, err);
    if (st != VC_OK)
        return st;
    /* the rest of the layout at the optimum, as the model placed it */
    vc_actuator a;
    st = vc_actuator_eval(vc_sizing_params(r->run[r->n_runs - 1].s), out->coil.height_m,
                          out->coil.thickness_m, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    out->magnet.thickness_m = a.D_m;
    if (d->magnet.height_m == 0) { /* underhung: magnets and iron follow the coil */
        out->magnet.height_m = a.magnet_height_m;
        out->iron.height_m = vc_actuator_layout_iron_height(d->magnet.gap_m, a.magnet_height_m);
    }
    out->coil.window_m = a.window_m;
    round_sized(d, out);
    return VC_OK;
}

vc_status vc_app_size_design(const vc_design *d, const vc_app_size_result *r, vc_design *out,
                             vc_error *err)
{
    if (!r->complete || !r->best || r->wire.N <= 0)
        return vc_error_set(err, VC_ERR_CHECK, NULL, 0, "the sizing has no complete result");
    *out = *d;
    out->coil.height_m = r->best->pt.h_b_m;
    out->coil.thickness_m = r->best->pt.l_b_m;
    out->coil.turns = r->wire.N;
    out->coil.wire_diameter_m = r->wire.d_m;
    return VC_OK;
}

static void render_wire(FILE *hum, FILE *warn, const vc_app_size_result *r)
{
    const vc_wire_choice *wc = &r->wire;
    fprintf(hum, "wire and turns at the optimum for %.4g V / %.4g A: %.3g mm x %d turns: R %.4g ohm, "
                 "Kf %.4g N/A, L %.4g mH (estimate), V_peak %.4g V, I_peak %.4g A, j_rms %.3g A/mm2, "
                 "P_j %.3g W, margin %.1f %%, space factor %.2f\n",
            r->V_max_V, r->I_max_A, wc->d_m * 1e3, wc->N, wc->R_ohm, wc->Kf_N_per_A, wc->L_H * 1e3,
            wc->V_peak_V, wc->I_peak_A, wc->j_rms_A_per_m2 * 1e-6, wc->P_j_mean_W, 100 * wc->margin,
            wc->space_factor);
    if (r->wire_warning[0] && warn)
        fprintf(warn, "vcoil: warning: %s\n", r->wire_warning);
    if (!r->have_design_coil)
        return;
    const vc_wire_choice *pc = &r->design_coil;
    fprintf(hum, "the design's coil (h_b %.4g mm, l_b %.4g mm, %.3g mm x %d turns): V_peak %.4g V, "
                 "I_peak %.4g A -> %s for %.4g V / %.4g A\n",
            r->coil_h_m * 1e3, r->coil_l_m * 1e3, r->coil_wire_d_m * 1e3, r->coil_turns, pc->V_peak_V,
            pc->I_peak_A, pc->margin >= 0 ? "feasible" : "NOT feasible", r->V_max_V, r->I_max_A);
}

/* The FEM in the loop (size --field fem): the analytic and the FEM optimum, E_j with
 * the centre Kf and with Kf(x), KKT, solves, the layout, iron and wire. */
/* Round: Bl from the axisymmetric FEM (per turn, against the disc circuit's). */
static void render_fem_round(FILE *hum, const vc_app_size_result *r)
{
    const vc_size_fem_result *f = r->fem;
    fprintf(hum, "FEM in the loop (docs/round.md, \"Sizing\"): Bl from the axisymmetric FEM instead "
                 "of the disc circuit\n");
    fprintf(hum, "  analytic optimum  height %.4f mm, depth %.4f mm: E_j %.5g J (circuit), %.5g J with "
                 "the FEM's Bl (%+.2f %% Bl)\n",
            f->analytic.h_b_m * 1e3, f->analytic.l_b_m * 1e3, f->analytic.E_total_J,
            f->E_fem_at_analytic_J, 100 * (f->kf_ratio_analytic - 1));
    fprintf(hum, "  FEM optimum       height %.4f mm, depth %.4f mm: E_j %.5g J with Bl at rest "
                 "%.4g N/A (%+.2f %% against the circuit); moved %+.2f %% / %+.2f %%\n",
            f->fem.h_b_m * 1e3, f->fem.l_b_m * 1e3, f->fem.pt.E_total_J, f->fem.pt.act.Kf_N_per_A,
            100 * (f->fem.kf_ratio - 1), 100 * f->moved_h_b_rel, 100 * f->moved_l_b_rel);
    fprintf(hum, "  KKT residual (FEM gradients) %.2g, %s; %d iterations (%d accepted), %ld FEM "
                 "solves, %.2f s CPU\n",
            f->kkt_residual, f->status, f->iterations, f->accepted, f->fem_solves, f->cpu_s);
}

static void render_fem(FILE *hum, const vc_app_size_result *r)
{
    const vc_size_fem_result *f = r->fem;
    const vc_app_size_session *ss = &r->ss;
    if (r->round) {
        render_fem_round(hum, r);
        return;
    }
    fprintf(hum, "FEM in the loop (docs/sizing.md): Kf from the FEM instead of eq. 7\n");
    fprintf(hum, "  analytic optimum  h_b %.4g mm, l_b %.4g mm: E_j %.4g J (eq. 7), %.4g J with the "
                 "FEM's Kf (%+.1f %% Kf)\n",
            f->analytic.h_b_m * 1e3, f->analytic.l_b_m * 1e3, f->analytic.E_total_J,
            f->E_fem_at_analytic_J, 100 * (f->kf_ratio_analytic - 1));
    fprintf(hum, "  FEM optimum       h_b %.4g mm, l_b %.4g mm: E_j %.4g J (%+.1f %% Kf against eq. 7); "
                 "moved %+.1f %% / %+.1f %% from the analytic optimum\n",
            f->fem.h_b_m * 1e3, f->fem.l_b_m * 1e3, f->fem.pt.E_total_J, 100 * (f->fem.kf_ratio - 1),
            100 * f->moved_h_b_rel, 100 * f->moved_l_b_rel);
    for (int k = 0; k < ss->np; k++)
        fprintf(hum, "    %-20s E_j %.4g J centre Kf, %.4g J Kf(x) over the stroke, %.4g J with the "
                     "wire's turns\n",
                ss->names[k], f->fem.pt.E_j_J[k], f->E_j_stroke_J[k], f->E_j_wire_J[k]);
    fprintf(hum, "  KKT residual (FEM gradients) %.2g, %s; %d iterations (%d accepted), %ld FEM "
                 "solves, %.2f s CPU\n",
            f->kkt_residual, f->status, f->iterations, f->accepted, f->fem_solves, f->cpu_s);
    fprintf(hum, "  coil mass %.4g g; magnets D %.4g mm x %.4g mm (%.4g g); window %.4g mm; iron %.4g x "
                 "%.4g mm (%.4g g per key%s)\n",
            f->fem.pt.act.mass_kg * 1e3, f->D_m * 1e3, f->magnet_height_m * 1e3,
            f->magnet_mass_kg * 1e3, f->window_m * 1e3, f->iron_thickness_m * 1e3,
            f->iron_height_m * 1e3, f->iron_mass_kg * 1e3, f->iron_chosen ? ", chosen" : "");
    if (f->iron_chosen)
        fprintf(hum, "  iron field %.2f %% of ideal iron's at the same geometry\n",
                100 * f->iron_field_ratio);
    if (f->n_stroke > 0)
        fprintf(hum, "  stroke +/-%.3g mm: Kf(x)/Kf(0) >= %.4f\n", f->stroke_m * 1e3,
                f->kf_stroke_min_ratio);
    fprintf(hum, "  wire %.3g mm x %d turns%s: R %.4g ohm, Kf %.4g N/A (FEM), V_peak %.4g V, "
                 "I_peak %.4g A\n",
            f->wire.d_m * 1e3, f->wire.N, f->wire_ok ? "" : " (outside the drive)", f->wire.R_ohm,
            f->wire.Kf_N_per_A, f->wire.V_peak_V, f->wire.I_peak_A);
}

static cJSON *fem_json(const vc_app_size_result *r)
{
    const vc_size_fem_result *f = r->fem;
    cJSON *j = cJSON_CreateObject();
    cJSON *ja = cJSON_AddObjectToObject(j, "analytic");
    vc_app_json_num(ja, "h_b_m", f->analytic.h_b_m);
    vc_app_json_num(ja, "l_b_m", f->analytic.l_b_m);
    vc_app_json_num(ja, "E_j_J", f->analytic.E_total_J);
    vc_app_json_num(ja, "E_j_fem_J", f->E_fem_at_analytic_J);
    vc_app_json_num(ja, "kf_ratio", f->kf_ratio_analytic);
    vc_app_json_num(j, "h_b_m", f->fem.h_b_m);
    vc_app_json_num(j, "l_b_m", f->fem.l_b_m);
    vc_app_json_num(j, "E_j_J", f->fem.pt.E_total_J);
    if (!r->round)
        vc_app_json_num(j, "E_j_stroke_J", f->E_stroke_total_J);
    vc_app_json_num(j, "kf_ratio", f->fem.kf_ratio);
    if (!r->round) /* round: the circuit's B_gap is not the FEM's mean B_r (docs/round.md) */
        vc_app_json_num(j, "B_gap_mean_T", f->fem.B_gap_mean_T);
    /* round: Bl at rest with the sizing's continuous turns (no wire choice) */
    vc_app_json_num(j, "Kf_N_per_A", r->round ? f->fem.pt.act.Kf_N_per_A : f->wire.Kf_N_per_A);
    vc_app_json_num(j, "mass_kg", f->fem.pt.act.mass_kg);
    vc_app_json_num(j, "max_violation", f->fem.max_violation);
    cJSON *jp = cJSON_AddArrayToObject(j, "profiles");
    for (int k = 0; k < r->ss.np; k++) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", r->ss.names[k]);
        vc_app_json_num(o, "E_j_J", f->fem.pt.E_j_J[k]);
        if (!r->round) {
            vc_app_json_num(o, "E_j_stroke_J", f->E_j_stroke_J[k]);
            vc_app_json_num(o, "E_j_wire_J", f->E_j_wire_J[k]);
        }
        cJSON_AddItemToArray(jp, o);
    }
    vc_app_json_num(j, "kkt_residual", f->kkt_residual);
    cJSON_AddBoolToObject(j, "converged", f->converged);
    cJSON_AddStringToObject(j, "status", f->status);
    vc_app_json_num(j, "iterations", f->iterations);
    vc_app_json_num(j, "fem_solves", (double)f->fem_solves);
    vc_app_json_num(j, "cpu_s", f->cpu_s);
    vc_app_json_num(j, "moved_h_b_rel", f->moved_h_b_rel);
    vc_app_json_num(j, "moved_l_b_rel", f->moved_l_b_rel);
    if (r->round) /* the cup is fixed: no magnet, iron, stroke or wire figures */
        return j;
    vc_app_json_num(j, "D_m", f->D_m);
    vc_app_json_num(j, "magnet_height_m", f->magnet_height_m);
    vc_app_json_num(j, "magnet_mass_kg", f->magnet_mass_kg);
    vc_app_json_num(j, "window_m", f->window_m);
    vc_app_json_num(j, "iron_thickness_m", f->iron_thickness_m);
    vc_app_json_num(j, "iron_height_m", f->iron_height_m);
    vc_app_json_num(j, "iron_mass_kg", f->iron_mass_kg);
    cJSON_AddBoolToObject(j, "iron_chosen", f->iron_chosen);
    if (f->iron_chosen)
        vc_app_json_num(j, "iron_field_ratio", f->iron_field_ratio);
    vc_app_json_num(j, "stroke_m", f->stroke_m);
    vc_app_json_num(j, "kf_stroke_min_ratio", f->kf_stroke_min_ratio);
    cJSON *jw = cJSON_AddObjectToObject(j, "wire");
    vc_app_json_num(jw, "wire_d_m", f->wire.d_m);
    vc_app_json_num(jw, "N_turns", f->wire.N);
    vc_app_json_num(jw, "R_ohm", f->wire.R_ohm);
    vc_app_json_num(jw, "V_peak_V", f->wire.V_peak_V);
    vc_app_json_num(jw, "i_peak_A", f->wire.I_peak_A);
    cJSON_AddBoolToObject(jw, "feasible", f->wire_ok);
    return j;
}

static double solver_difference(const vc_app_size_run *run)
{
    return fabs(run->opt[0].pt.E_total_J - run->opt[1].pt.E_total_J) /
           fmax(run->opt[0].pt.E_total_J, 1e-300);
}

/* The design's own coil (round.coil_height, round.coil_depth) in problem s. */
static void round_design_coil(FILE *hum, const vc_app_size_result *r, const vc_sizing *s, int profile)
{
    vc_sizing_point pt;
    if (vc_sizing_point_eval(s, r->coil_h_m, r->coil_l_m, &pt, NULL) != VC_OK) {
        fprintf(hum, "  %-22s design's coil: not a winding the model evaluates\n", "");
        return;
    }
    fprintf(hum, "  %-22s design height %7.3f mm  depth %6.3f mm  Bl %.4g N/A  E_j %.5g J  m %.4g g\n",
            "", r->coil_h_m * 1e3, r->coil_l_m * 1e3, pt.act.Kf_N_per_A,
            profile >= 0 ? pt.E_j_J[profile] : pt.E_total_J, pt.act.mass_kg * 1e3);
}

void vc_app_size_render_text(FILE *hum, FILE *warn, const vc_app_size_result *r)
{
    if (r->round)
        fprintf(hum, "round presizing (docs/round.md): minimum E_j over the winding's height and "
                "depth; outer diameter %.4g mm (the cup's), mass <= %.4g g, stroke %.4g mm\n",
                r->width_m * 1e3, r->lim.mass_max_kg * 1e3,
                r->n_runs > 0 ? vc_sizing_stroke(r->run[0].s) * 1e3 : 0.0);
    else
    fprintf(hum, "presizing (paper 2.5.1): minimum E_j over h_b, l_b; width %.4g mm, mass <= %.4g g\n",
            r->width_m * 1e3, r->lim.mass_max_kg * 1e3);
    for (int k = 0; k < r->n_runs; k++) {
        const vc_app_size_run *run = &r->run[k];
        const char *label = run->combined ? "all profiles" : run->name;
        for (int q = 0; q < 2; q++)
            if (run->opt[q].ok)
                print_optimum(hum, label, run->s, &run->opt[q], run->combined ? -1 : 0);
        if (run->opt[0].ok && run->opt[1].ok) {
            double rd = solver_difference(run);
            fprintf(hum, "  %-22s        Ipopt and NLopt E_j differ by %.2e (relative)%s\n", "", rd,
                    rd > 1e-4 ? "  MORE THAN 1e-4" : "");
        }
        if (r->round)
            round_design_coil(hum, r, run->s, run->combined ? -1 : 0);
    }
    if (r->have_wire)
        render_wire(hum, warn, r);
    if (r->fem)
        render_fem(hum, r);
    if (r->written[0])
        fprintf(hum, "sized design written to %s\n", r->written);
}

static void wire_json(cJSON *root, const vc_app_size_result *r)
{
    const vc_wire_choice *wc = &r->wire;
#define W(key, m, scale) {key, offsetof(vc_wire_choice, m), scale, 0}
#define N_TURNS {"N_turns", offsetof(vc_wire_choice, N), 0, 1}
    static const vc_app_json_field wire[] = {
        W("wire_d_m", d_m, 0),
        W("wire_d_overall_m", d_overall_m, 0),
        N_TURNS,
        W("R_ohm", R_ohm, 0),
        W("Kf_N_per_A", Kf_N_per_A, 0),
        W("L_H", L_H, 0),
        W("V_peak_V", V_peak_V, 0),
        W("i_peak_A", I_peak_A, 0),
        W("j_rms_A_per_mm2", j_rms_A_per_m2, 1e-6), /* A/m2 -> A/mm2 */
        W("P_j_mean_W", P_j_mean_W, 0),
        W("margin", margin, 0)};
    /* the design's own coil (coil.turns set) at the optimum geometry */
    static const vc_app_json_field coil[] = {
        N_TURNS, W("wire_d_m", d_m, 0), W("V_peak_V", V_peak_V, 0),
        W("i_peak_A", I_peak_A, 0), W("margin", margin, 0)};
#undef W
#undef N_TURNS
    cJSON *jw = cJSON_AddObjectToObject(root, "wire");
    vc_app_json_fields(jw, wc, wire, sizeof wire / sizeof wire[0]);
    cJSON_AddBoolToObject(jw, "feasible", wc->margin >= 0);
    if (!r->have_design_coil)
        return;
    const vc_wire_choice *pc = &r->design_coil;
    cJSON *jd = cJSON_AddObjectToObject(root, "design_coil");
    vc_app_json_fields(jd, pc, coil, sizeof coil / sizeof coil[0]);
    cJSON_AddBoolToObject(jd, "feasible", pc->margin >= 0);
}

cJSON *vc_app_size_render_json(const char *design, const vc_app_size_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", design);
    cJSON_AddStringToObject(root, "objective", vc_objective_kind_str(r->lim.objective));
    if (r->round)
        cJSON_AddStringToObject(root, "kind", "round");
    cJSON *jprof = cJSON_AddArrayToObject(root, "profiles");
    for (int k = 0; k < r->n_runs; k++) {
        const vc_app_size_run *run = &r->run[k];
        cJSON *jr = cJSON_CreateObject();
        cJSON_AddStringToObject(jr, "name", run->name);
        for (int q = 0; q < 2; q++)
            if (run->opt[q].ok)
                cJSON_AddItemToObject(jr, q == 0 ? "ipopt" : "nlopt",
                                      optimum_json(run->s, &run->opt[q], run->combined ? -1 : 0));
        if (run->opt[0].ok && run->opt[1].ok)
            vc_app_json_num(jr, "E_j_relative_difference", solver_difference(run));
        if (run->combined)
            cJSON_AddItemToObject(root, "combined", jr);
        else
            cJSON_AddItemToArray(jprof, jr);
    }
    if (r->have_wire)
        wire_json(root, r);
    /* new keys only: the analytic keys above keep their meaning */
    if (r->fem) {
        cJSON_AddStringToObject(root, "field", vc_field_str(r->field));
        cJSON_AddItemToObject(root, "fem_sizing", fem_json(r));
    }
    if (r->written[0])
        cJSON_AddStringToObject(root, "written", r->written);
    return root;
}

void vc_app_size_free(vc_app_size_result *r)
{
    free(r->fem);
    r->fem = NULL;
    for (int k = 0; k < VC_APP_SIZE_MAX_RUNS; k++) {
        clear_opts(r->run[k].opt);
        vc_sizing_free(&r->run[k].s);
    }
    session_free(&r->ss);
}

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
        st = solve_problem(s, d, optimizer, opt, err);
    if (st == VC_OK) {
        const optimum *best = first_ok(opt);
        double agree = (opt[0].ok && opt[1].ok)
                           ? fabs(opt[0].pt.E_total_J - opt[1].pt.E_total_J) / opt[0].pt.E_total_J
                           : 0;
        double r[SW_NCOL] = {v, best->pt.h_b_m, best->pt.l_b_m, best->pt.act.D_m, best->pt.E_total_J,
                             best->pt.act.mass_kg, agree,
                             best->r.converged && (!opt[1].ok || opt[1].r.converged)};
        memcpy(row, r, sizeof r);
    }
    clear_opts(opt);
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
    vc_status st = fem_sizing(d, ss, o, NULL, fr, err);
    if (st == VC_OK) {
        double q[SW_FEM] = {fr->fem.h_b_m, fr->fem.l_b_m, fr->fem.pt.E_total_J, fr->E_stroke_total_J,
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
            st = load_profiles(&ss, df, o, err);
        if (st == VC_OK)
            st = size_point(&df->d, &ss, o->optimizer, v, &r->rows[i * SW_NCOL], err);
        if (st == VC_OK && fem)
            st = size_point_fem(&df->d, &ss, o, &r->fem[i * SW_FEM], err);
        if (st == VC_OK)
            r->n = i + 1;
    }
    session_free(&ss);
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

vc_status vc_app_size_pareto(const vc_design *d, const vc_app_size_result *r, int n, const char *csv,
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
            st = solve_problem(s, d, 1, opt, err);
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
        clear_opts(opt);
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
