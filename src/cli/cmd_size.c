/* cmd_size.c - `vcoil size DESIGN`: the presizing of paper 2.5.1 (Table 1) with
 * Ipopt and NLopt, the turns and wire choice of 2.6, sweeps and the Pareto front. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/consts.h"
#include "core/csv.h"
#include "app/plot.h"
#include "core/units.h"
#include "optim/optim.h"

static const char USAGE[] =
    "usage: vcoil size DESIGN [--profile F]... [--optimizer nlopt|ipopt|both] [--plot MAP.png]\n"
    "                  [--history H.png] [--sweep SECTION.KEY=FROM:TO:STEPS] [--pareto N]\n"
    "                  [--csv F.csv] [--set S.K=V]... [--json]\n"
    "Minimises the Joule energy E_j = int R i^2 dt over the bundle height h_b and thickness\n"
    "l_b (paper 2.5.1) for each profile alone and for all together (optim.objective), under\n"
    "the width and mass constraints and the [limits] a design sets; then picks the wire and\n"
    "turns that keep the drive's voltage and current with the largest margin (paper 2.6).\n"
    "--profile F   a CSV profile or a built-in kind (default: optim.profiles)\n"
    "--plot F      E_j over (h_b, l_b) with the constraint boundaries and both optima\n"
    "--history F   the convergence history of both solvers\n"
    "--sweep K=A:B:N  re-size for N values of a design key (e.g. key.width=10mm:18mm:9)\n"
    "--pareto N    N points of the Joule energy / coil mass front (epsilon constraint)\n"
    "--csv F       the sweep or Pareto table as CSV\n";

enum { MAX_PROF = 8 };

typedef struct {
    const char *profiles[MAX_PROF];
    int n_profiles;
    int optimizer; /* 0 nlopt, 1 ipopt, 2 both; -1: the design's */
    const char *plot, *history, *sweep, *csv;
    int pareto;
} size_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    size_opts *o = user;
    if (strcmp(name, "--profile") == 0) {
        if (o->n_profiles == MAX_PROF) {
            fprintf(stderr, "vcoil: error: at most %d profiles\n", MAX_PROF);
            return 1;
        }
        o->profiles[o->n_profiles++] = value;
    } else if (strcmp(name, "--optimizer") == 0) {
        if (strcmp(value, "nlopt") == 0)
            o->optimizer = 0;
        else if (strcmp(value, "ipopt") == 0)
            o->optimizer = 1;
        else if (strcmp(value, "both") == 0)
            o->optimizer = 2;
        else {
            fprintf(stderr, "vcoil: error: --optimizer: '%s' is not nlopt, ipopt or both\n", value);
            return 1;
        }
    } else if (strcmp(name, "--plot") == 0) {
        o->plot = value;
    } else if (strcmp(name, "--history") == 0) {
        o->history = value;
    } else if (strcmp(name, "--sweep") == 0) {
        o->sweep = value;
    } else if (strcmp(name, "--csv") == 0) {
        o->csv = value;
    } else if (strcmp(name, "--pareto") == 0) {
        o->pareto = atoi(value);
        if (o->pareto < 2 || o->pareto > 500) {
            fprintf(stderr, "vcoil: error: --pareto: need 2..500 points\n");
            return 1;
        }
    }
    return 0;
}

/* Everything loaded for one sizing session. */
typedef struct {
    vc_design_file *df;
    vc_profile *prof[MAX_PROF];
    char names[MAX_PROF][128];
    int np;
    vc_sizing_profile sp[MAX_PROF];
} session;

static void session_free(session *ss)
{
    for (int k = 0; k < ss->np; k++)
        vc_profile_free(&ss->prof[k]);
    vc_design_free(&ss->df);
}

static vc_status load_profiles(session *ss, const size_opts *o, vc_error *err)
{
    const char *list[MAX_PROF];
    int n = 0;
    char buf[MAX_PROF][VC_PATH_MAX];
    if (o->n_profiles > 0) {
        for (int k = 0; k < o->n_profiles; k++)
            list[n++] = o->profiles[k];
    } else {
        n = vc_design_profiles(ss->df, buf, MAX_PROF, err); /* against the design's folder */
        if (n < 0)
            return err->status;
        for (int k = 0; k < n; k++)
            list[k] = buf[k];
    }
    if (n == 0)
        return vc_error_set(err, VC_ERR_INPUT, ss->df->path, 0,
                            "no profiles: give --profile or set optim.profiles");
    double weights[MAX_PROF];
    for (int k = 0; k < MAX_PROF; k++)
        weights[k] = 1;
    if (ss->df->d.optim.objective == VC_OBJ_WEIGHTED) {
        char wb[VC_DESIGN_STR];
        snprintf(wb, sizeof wb, "%s", ss->df->d.optim.weights);
        int k = 0;
        for (char *tok = strtok(wb, ","); tok && k < MAX_PROF; tok = strtok(NULL, ","), k++) {
            char *end;
            weights[k] = strtod(tok, &end);
            if (end == tok || !(weights[k] >= 0))
                return vc_error_set(err, VC_ERR_INPUT, ss->df->path, 0,
                                    "optim.weights: '%s' is not a non-negative number", tok);
        }
        if (k != n)
            return vc_error_set(err, VC_ERR_INPUT, ss->df->path, 0,
                                "optim.weights has %d values for %d profiles", k, n);
    }
    for (int k = 0; k < n; k++) {
        vc_status st = vc_cli_get_profile(list[k], &ss->prof[k], err);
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

/* One optimum with the figures of the size JSON (docs/architecture.md). */
typedef struct {
    vc_solve_result r;
    vc_sizing_point pt;
    vc_actuator act_n;       /* with the design's wire and whole turns */
    int ok;
} optimum;

static void solve_opts_from_design(const vc_design *d, vc_solve_opts *o)
{
    vc_solve_opts_default(o);
    o->xtol_rel = d->optim.xtol;
    o->max_eval = d->optim.max_eval;
    o->seed = (unsigned)d->optim.seed;
    o->global = (vc_global_kind)d->optim.global; /* one list: core/choices.h */
    o->local = (vc_local_kind)d->optim.local;
    o->ipopt_print_level = getenv("VC_IPOPT_PRINT") ? 5 : 0; /* debugging aid */
}

static vc_status run_solver(vc_sizing *s, const vc_design *d, vc_solver_kind k, optimum *out,
                            vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_solve_opts o;
    solve_opts_from_design(d, &o);
    double z0[3];
    vc_sizing_start(s, d->coil.height_m, d->coil.thickness_m, z0);
    vc_status st = vc_sizing_solve(s, k, &o, z0, &out->r, err);
    if (st != VC_OK)
        return st;
    st = vc_sizing_point_eval(s, out->r.z[0] * 1e-3, out->r.z[1] * 1e-3, &out->pt, err);
    if (st != VC_OK)
        return st;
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
    vc_cli_json_num(j, "h_b_m", pt->h_b_m);
    vc_cli_json_num(j, "l_b_m", pt->l_b_m);
    vc_cli_json_num(j, "D_m", pt->act.D_m);
    if (profile >= 0) {
        vc_cli_json_num(j, "E_j_J", pt->E_j_J[profile]);
        vc_cli_json_num(j, "P_j_mean_W", pt->P_j_mean_W[profile]);
        vc_cli_json_num(j, "j_rms_A_per_mm2", pt->j_rms_A_per_m2[profile] * 1e-6);
        vc_cli_json_num(j, "j_peak_A_per_mm2", pt->j_peak_A_per_m2[profile] * 1e-6);
    } else {
        vc_cli_json_num(j, "E_j_J", pt->E_total_J);
        cJSON *per = cJSON_AddObjectToObject(j, "E_j_per_profile_J");
        for (int k = 0; k < vc_sizing_n_profiles(s); k++)
            vc_cli_json_num(per, vc_sizing_profile_name(s, k), pt->E_j_J[k]);
    }
    vc_cli_json_num(j, "mass_kg", pt->act.mass_kg);
    vc_cli_json_num(j, "R_ohm", o->act_n.R_ohm);
    vc_cli_json_num(j, "Kf_N_per_A", o->act_n.Kf_N_per_A);
    vc_cli_json_num(j, "B_gap_T", pt->act.B_T);
    vc_cli_json_num(j, "N_turns", o->act_n.N);
    vc_cli_json_num(j, "wire_d_m", o->act_n.A_wire_m2 > 0 ? sqrt(4 * o->act_n.A_wire_m2 / VC_PI) : 0);
    cJSON *act = cJSON_AddArrayToObject(j, "active_constraints");
    for (int i = 0; i < vc_sizing_n_cons(s); i++) {
        if (o->r.c[i] > -1e-6) {
            cJSON *a = cJSON_CreateObject();
            cJSON_AddStringToObject(a, "name", vc_sizing_con_name(s, i));
            vc_cli_json_num(a, "value", o->r.c[i]);
            vc_cli_json_num(a, "multiplier", o->r.lambda[i]);
            cJSON_AddItemToArray(act, a);
        }
    }
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    cJSON *bnd = cJSON_AddArrayToObject(j, "active_bounds");
    const char *vn[2] = {"h_b", "l_b"};
    for (int v = 0; v < 2; v++) {
        double tol = 1e-7 * (hi[v] - lo[v]);
        if (o->r.z[v] - lo[v] < tol)
            cJSON_AddItemToArray(bnd, cJSON_CreateString(v == 0 ? "h_b >= optim.h_b_min" : "l_b >= optim.l_b_min"));
        else if (hi[v] - o->r.z[v] < tol)
            cJSON_AddItemToArray(bnd, cJSON_CreateString(vn[v]));
    }
    cJSON_AddNumberToObject(j, "evaluations", (double)o->r.evaluations);
    if (o->r.solver == VC_SOLVER_NLOPT)
        cJSON_AddNumberToObject(j, "global_evaluations", (double)o->r.global_evaluations);
    cJSON_AddBoolToObject(j, "converged", o->r.converged);
    cJSON_AddStringToObject(j, "status", o->r.status_msg);
    vc_cli_json_num(j, "kkt_residual", o->r.kkt_residual);
    vc_cli_json_num(j, "max_violation", o->r.max_violation);
    vc_cli_json_num(j, "time_s", o->r.time_s);
    return j;
}

static void print_optimum(FILE *fp, const char *label, const vc_sizing *s, const optimum *o,
                          int profile)
{
    const vc_sizing_point *pt = &o->pt;
    double E = profile >= 0 ? pt->E_j_J[profile] : pt->E_total_J;
    double P = profile >= 0 ? pt->P_j_mean_W[profile] : (double)NAN;
    fprintf(fp, "  %-22s %-6s h_b %7.3f mm  l_b %6.3f mm  D %5.3f mm  E_j %.5g J", label,
            vc_solver_kind_str(o->r.solver), pt->h_b_m * 1e3, pt->l_b_m * 1e3, pt->act.D_m * 1e3, E);
    if (profile >= 0)
        fprintf(fp, "  P_j %.4g W", P);
    fprintf(fp, "  m %.4g g  %ld evals%s\n", pt->act.mass_kg * 1e3, o->r.evaluations,
            o->r.converged ? "" : "  NOT CONVERGED");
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

/* E_j over the (h_b, l_b) box, the width and mass boundaries, both optima. */
static vc_status plot_map(const char *path, const vc_sizing *s, const vc_actuator_params *p,
                          const vc_sizing_limits *lim, const optimum opt[2], vc_error *err)
{
    enum { NX = 90, NY = 90 };
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    double *val = malloc(NX * NY * sizeof *val);
    double *seg = malloc(2000 * 4 * sizeof *seg);
    if (!val || !seg) {
        free(val);
        free(seg);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    /* x: l_b (mm), y: h_b (mm); the field is log10 E_j so the valley shows */
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double l = (lo[1] + (hi[1] - lo[1]) * i / (NX - 1)) * 1e-3;
            double h = (lo[0] + (hi[0] - lo[0]) * j / (NY - 1)) * 1e-3;
            vc_sizing_point pt;
            val[j * NX + i] = vc_sizing_point_eval(s, h, l, &pt, NULL) == VC_OK && pt.E_total_J > 0
                                  ? log10(pt.E_total_J)
                                  : (double)NAN;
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
    /* width boundary: 2 D + l_b + 2 g = w with D at its minimum (or fixed) */
    double D = p->magnet_thickness_m > 0 ? p->magnet_thickness_m : lim->magnet_min_m;
    double lw = p->width_m - 2 * p->clearance_m - 2 * D;
    if (lw > lo[1] * 1e-3 && lw < hi[1] * 1e-3) {
        double *q = &seg[4 * ns++];
        q[0] = lw;
        q[1] = lo[0] * 1e-3;
        q[2] = lw;
        q[3] = hi[0] * 1e-3;
    }
    /* optima: crosses */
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
    vc_field_plot fp = {.nx = NX, .ny = NY, .x0 = lo[1] * 1e-3, .x1 = hi[1] * 1e-3,
                        .y0 = lo[0] * 1e-3, .y1 = hi[0] * 1e-3, .value = val, .contour = val,
                        .n_contours = 16, .seg = seg, .n_seg = ns, .axis_scale = 1e3,
                        .axis_unit = "mm", .bar_label = "log10 E_j (J)",
                        .title = "E_j: mass and width limits (red), x Ipopt, + NLopt",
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

static int do_sweep(const char *design, const vc_cli_common *c, const size_opts *o)
{
    vc_cli_sweep sw;
    int prc = vc_cli_sweep_parse(o->sweep, &sw);
    if (prc)
        return prc;
    if (sw.steps < 2)
        return vc_cli_usage("--sweep: a sizing sweep needs at least 2 steps");
    const char *key = sw.key;
    int steps = sw.steps;
    vc_error err;
    vc_error_clear(&err);
    enum { NCOL = 8 };
    double *rows = calloc((size_t)steps * NCOL, sizeof *rows);
    if (!rows)
        return VC_EXIT_NUMERIC;
    FILE *hum = c->json ? stderr : stdout;
    fprintf(hum, "sizing sweep of %s from %.6g to %.6g%s%s in %d steps (Ipopt%s)\n", key,
            vc_cli_sweep_display(&sw, sw.from), vc_cli_sweep_display(&sw, sw.to),
            sw.unit[0] ? " " : "", sw.unit, steps,
            o->optimizer == 2 ? " and NLopt" : "");
    char label[64];
    snprintf(label, sizeof label, "%s %s", sw.name, sw.unit);
    fprintf(hum, "  %10s %10s %10s %10s %12s %10s %8s\n", label, "h_b mm", "l_b mm", "D mm", "E_j J",
            "mass g", "agree");
    cJSON *arr = cJSON_CreateArray();
    int rc = VC_EXIT_OK;
    for (int i = 0; i < steps; i++) {
        double v = vc_cli_sweep_value(&sw, i);
        vc_cli_common c2 = *c;
        char set[200];
        if ((rc = vc_cli_sweep_add_set(&sw, i, &c2, set, sizeof set)) != 0)
            break;
        session ss;
        memset(&ss, 0, sizeof ss);
        rc = vc_cli_load_design(design, &c2, &ss.df);
        if (rc)
            break;
        vc_status st = load_profiles(&ss, o, &err);
        vc_actuator_params p;
        vc_sizing_limits lim;
        vc_sizing *s = NULL;
        optimum opt[2];
        memset(opt, 0, sizeof opt);
        if (st == VC_OK) {
            vc_actuator_params_from_design(&ss.df->d, &p, NULL, NULL);
            vc_sizing_limits_from_design(&ss.df->d, &lim);
            st = vc_sizing_new(&p, ss.sp, ss.np, &lim, &s, &err);
        }
        if (st == VC_OK)
            st = solve_problem(s, &ss.df->d, o->optimizer == 0 ? 0 : (o->optimizer == 2 ? 2 : 1), opt, &err);
        if (st != VC_OK) {
            clear_opts(opt);
            vc_sizing_free(&s);
            session_free(&ss);
            rc = vc_cli_fail(&err);
            break;
        }
        const optimum *best = first_ok(opt);
        double agree = (opt[0].ok && opt[1].ok)
                           ? fabs(opt[0].pt.E_total_J - opt[1].pt.E_total_J) / opt[0].pt.E_total_J
                           : 0;
        double *r = &rows[i * NCOL];
        r[0] = v;
        r[1] = best->pt.h_b_m;
        r[2] = best->pt.l_b_m;
        r[3] = best->pt.act.D_m;
        r[4] = best->pt.E_total_J;
        r[5] = best->pt.act.mass_kg;
        r[6] = agree;
        r[7] = best->r.converged && (!opt[1].ok || opt[1].r.converged);
        fprintf(hum, "  %10.4g %10.4f %10.4f %10.4f %12.6g %10.4g %8.1e%s\n", vc_cli_sweep_display(&sw, v),
                r[1] * 1e3, r[2] * 1e3, r[3] * 1e3, r[4], r[5] * 1e3, agree,
                r[7] ? "" : "  not converged");
        cJSON *j = cJSON_CreateObject();
        vc_cli_json_num(j, "value_si", v);
        vc_cli_json_num(j, "h_b_m", r[1]);
        vc_cli_json_num(j, "l_b_m", r[2]);
        vc_cli_json_num(j, "D_m", r[3]);
        vc_cli_json_num(j, "E_j_J", r[4]);
        vc_cli_json_num(j, "mass_kg", r[5]);
        vc_cli_json_num(j, "solver_relative_difference", r[6]);
        cJSON_AddBoolToObject(j, "converged", (int)r[7]);
        cJSON_AddItemToArray(arr, j);
        clear_opts(opt);
        vc_sizing_free(&s);
        session_free(&ss);
    }
    if (rc == VC_EXIT_OK && o->csv) {
        char colname[200];
        snprintf(colname, sizeof colname, "%s_%s", key, vc_dim_si_unit(vc_design_key(sw.index)->dim));
        for (char *q = colname; *q; q++)
            if (*q == '.' || *q == '/' || *q == ' ')
                *q = '_';
        const char *names[NCOL] = {colname, "h_b_m", "l_b_m", "D_m", "E_j_J", "mass_kg",
                                   "solver_relative_difference", "converged"};
        vc_error_clear(&err);
        if (vc_csv_write(o->csv, "vcoil size --sweep", names, NCOL, rows, steps, &err) != VC_OK)
            rc = vc_cli_fail(&err);
    }
    if (rc == VC_EXIT_OK && o->plot) {
        double *x = malloc((size_t)steps * sizeof *x), *col[4];
        for (int k = 0; k < 4; k++)
            col[k] = malloc((size_t)steps * sizeof(double));
        for (int i = 0; i < steps; i++) {
            x[i] = vc_cli_sweep_display(&sw, rows[i * NCOL]);
            col[0][i] = rows[i * NCOL + 4];
            col[1][i] = rows[i * NCOL + 1] * 1e3;
            col[2][i] = rows[i * NCOL + 2] * 1e3;
            col[3][i] = rows[i * NCOL + 5] * 1e3;
        }
        vc_series s0 = {"E_j", x, col[0], steps, VC_LINE_SOLID, 2};
        vc_series s1 = {"h_b", x, col[1], steps, VC_LINE_SOLID, 3};
        vc_series s2 = {"l_b", x, col[2], steps, VC_LINE_SOLID, 4};
        vc_series s3 = {"mass", x, col[3], steps, VC_LINE_SOLID, 5};
        vc_panel pn[4] = {{"E_j (J)", &s0, 1, 0}, {"h_b (mm)", &s1, 1, 0}, {"l_b (mm)", &s2, 1, 0},
                          {"mass (g)", &s3, 1, 0}};
        char xl[160];
        snprintf(xl, sizeof xl, "%s (%s)", key, sw.unit);
        vc_figure f = {"Optimum against the swept key", xl, 900, 1000, 0};
        vc_error_clear(&err);
        if (vc_plot_panels(o->plot, &f, pn, 4, &err) != VC_OK)
            rc = vc_cli_fail(&err);
        free(x);
        for (int k = 0; k < 4; k++)
            free(col[k]);
    }
    free(rows);
    if (rc == VC_EXIT_OK && c->json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "sweep", key);
        cJSON_AddItemToObject(root, "points", arr);
        return vc_cli_print_json(root);
    }
    cJSON_Delete(arr);
    return rc;
}

/* Epsilon-constraint Pareto front of E_j against coil mass. */
static int do_pareto(session *ss, const vc_cli_common *c, const size_opts *o, vc_actuator_params *p,
                     vc_sizing_limits *lim, double m_free)
{
    int n = o->pareto;
    enum { NCOL = 5 };
    double *rows = calloc((size_t)n * NCOL, sizeof *rows);
    if (!rows)
        return VC_EXIT_NUMERIC;
    FILE *hum = c->json ? stderr : stdout;
    fprintf(hum, "Pareto front E_j / mass (epsilon constraint on the mass, Ipopt)\n");
    fprintf(hum, "  %10s %10s %10s %12s\n", "mass g", "h_b mm", "l_b mm", "E_j J");
    int rc = VC_EXIT_OK, nok = 0;
    vc_error err;
    for (int i = 0; i < n; i++) {
        vc_sizing_limits l2 = *lim;
        l2.mass_max_kg = m_free * (0.15 + 0.85 * i / (n - 1));
        vc_sizing *s = NULL;
        optimum opt[2];
        memset(opt, 0, sizeof opt);
        vc_error_clear(&err);
        vc_status st = vc_sizing_new(p, ss->sp, ss->np, &l2, &s, &err);
        if (st == VC_OK)
            st = solve_problem(s, &ss->df->d, 1, opt, &err);
        if (st == VC_OK && opt[0].r.converged) {
            double *r = &rows[nok++ * NCOL];
            r[0] = l2.mass_max_kg;
            r[1] = opt[0].pt.act.mass_kg;
            r[2] = opt[0].pt.h_b_m;
            r[3] = opt[0].pt.l_b_m;
            r[4] = opt[0].pt.E_total_J;
            fprintf(hum, "  %10.4g %10.4f %10.4f %12.6g\n", r[1] * 1e3, r[2] * 1e3, r[3] * 1e3, r[4]);
        } else if (st == VC_OK) {
            fprintf(hum, "  %10.4g   infeasible (%s)\n", l2.mass_max_kg * 1e3, opt[0].r.status_msg);
        }
        clear_opts(opt);
        vc_sizing_free(&s);
        if (st != VC_OK && st != VC_ERR_CHECK) {
            rc = vc_cli_fail(&err);
            break;
        }
    }
    if (rc == VC_EXIT_OK && o->csv) {
        const char *names[NCOL] = {"mass_max_kg", "mass_kg", "h_b_m", "l_b_m", "E_j_J"};
        vc_error_clear(&err);
        if (vc_csv_write(o->csv, "vcoil size --pareto: minimum E_j for each coil-mass limit", names,
                         NCOL, rows, nok, &err) != VC_OK)
            rc = vc_cli_fail(&err);
    }
    if (rc == VC_EXIT_OK && o->plot && nok > 1) {
        double *x = malloc((size_t)nok * sizeof *x), *y = malloc((size_t)nok * sizeof *y);
        for (int i = 0; i < nok; i++) {
            x[i] = rows[i * NCOL + 1] * 1e3;
            y[i] = rows[i * NCOL + 4];
        }
        vc_series sr = {"Pareto front", x, y, nok, VC_LINE_SOLID, 2};
        vc_panel pn = {"E_j (J)", &sr, 1, 1};
        vc_figure f = {"Joule energy against coil mass", "coil mass (g)", 900, 600, 0};
        vc_error_clear(&err);
        if (vc_plot_panels(o->plot, &f, &pn, 1, &err) != VC_OK)
            rc = vc_cli_fail(&err);
        free(x);
        free(y);
    }
    if (rc == VC_EXIT_OK && c->json) {
        cJSON *root = cJSON_CreateObject();
        cJSON *arr = cJSON_AddArrayToObject(root, "pareto");
        for (int i = 0; i < nok; i++) {
            cJSON *j = cJSON_CreateObject();
            vc_cli_json_num(j, "mass_kg", rows[i * NCOL + 1]);
            vc_cli_json_num(j, "h_b_m", rows[i * NCOL + 2]);
            vc_cli_json_num(j, "l_b_m", rows[i * NCOL + 3]);
            vc_cli_json_num(j, "E_j_J", rows[i * NCOL + 4]);
            cJSON_AddItemToArray(arr, j);
        }
        free(rows);
        return vc_cli_print_json(root);
    }
    free(rows);
    return rc;
}

int vc_cli_size(int argc, char **argv)
{
    static const char *const own[] = {"--profile", "--optimizer", "--plot", "--history", "--sweep",
                                      "--csv", "--pareto", NULL};
    vc_cli_common c;
    size_opts o;
    memset(&o, 0, sizeof o);
    o.optimizer = -1;
    int rc = vc_cli_parse(argc, argv, own, NULL, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_pos != 1) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    session ss;
    memset(&ss, 0, sizeof ss);
    rc = vc_cli_load_design(c.pos[0], &c, &ss.df);
    if (rc)
        return rc;
    if (o.optimizer < 0)
        o.optimizer = ss.df->d.optim.optimizer == 0 ? 0 : (ss.df->d.optim.optimizer == 1 ? 1 : 2);
    if (o.sweep) {
        session_free(&ss);
        return do_sweep(c.pos[0], &c, &o);
    }
    vc_error err;
    vc_error_clear(&err);
    vc_status st = load_profiles(&ss, &o, &err);
    if (st != VC_OK) {
        session_free(&ss);
        return vc_cli_fail(&err);
    }
    const vc_design *d = &ss.df->d;
    vc_actuator_params p;
    vc_sizing_limits lim;
    vc_actuator_params_from_design(d, &p, NULL, NULL);
    vc_sizing_limits_from_design(d, &lim);
    FILE *hum = c.json ? stderr : stdout;
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", c.pos[0]);
    cJSON_AddStringToObject(root, "objective", vc_objective_kind_str(lim.objective));
    cJSON *jprof = cJSON_AddArrayToObject(root, "profiles");
    int infeasible = 0;
    char why[1024] = "";
    fprintf(hum, "presizing (paper 2.5.1): minimum E_j over h_b, l_b; width %.4g mm, mass <= %.4g g\n",
            d->key.width_m * 1e3, lim.mass_max_kg * 1e3);
    /* each profile alone (Table 1), then all together */
    int n_runs = ss.np > 1 ? ss.np + 1 : 1;
    optimum last[2];
    memset(last, 0, sizeof last);
    vc_sizing *s_last = NULL;
    for (int run = 0; run < n_runs; run++) {
        int combined = run == ss.np;
        vc_sizing *s = NULL;
        st = vc_sizing_new(&p, combined ? ss.sp : &ss.sp[run], combined ? ss.np : 1, &lim, &s, &err);
        if (st == VC_ERR_CHECK) {
            infeasible = 1;
            snprintf(why, sizeof why, "%s", err.msg);
            break;
        }
        optimum opt[2];
        if (st == VC_OK)
            st = solve_problem(s, d, o.optimizer, opt, &err);
        if (st != VC_OK) {
            vc_sizing_free(&s);
            cJSON_Delete(root);
            session_free(&ss);
            return vc_cli_fail(&err);
        }
        const char *label = combined ? "all profiles" : ss.names[run];
        cJSON *jr = cJSON_CreateObject();
        cJSON_AddStringToObject(jr, "name", combined ? "all" : ss.names[run]);
        for (int k = 0; k < 2; k++) {
            if (!opt[k].ok)
                continue;
            print_optimum(hum, label, s, &opt[k], combined ? -1 : 0);
            cJSON_AddItemToObject(jr, k == 0 ? "ipopt" : "nlopt", optimum_json(s, &opt[k], combined ? -1 : 0));
            if (!opt[k].r.converged && opt[k].r.max_violation > 1e-6) {
                infeasible = 1;
                violated(s, &opt[k], why, sizeof why);
            }
        }
        if (opt[0].ok && opt[1].ok) {
            double rd = fabs(opt[0].pt.E_total_J - opt[1].pt.E_total_J) /
                        fmax(opt[0].pt.E_total_J, 1e-300);
            vc_cli_json_num(jr, "E_j_relative_difference", rd);
            fprintf(hum, "  %-22s        Ipopt and NLopt E_j differ by %.2e (relative)%s\n", "", rd,
                    rd > 1e-4 ? "  MORE THAN 1e-4" : "");
        }
        if (combined)
            cJSON_AddItemToObject(root, "combined", jr);
        else
            cJSON_AddItemToArray(jprof, jr);
        if (run == n_runs - 1) {
            memcpy(last, opt, sizeof last);
            s_last = s;
        } else {
            clear_opts(opt);
            vc_sizing_free(&s);
        }
    }
    if (infeasible) {
        fprintf(stderr, "vcoil: error: %s: the limits cannot all be met: %s\n", c.pos[0], why);
        clear_opts(last);
        vc_sizing_free(&s_last);
        cJSON_Delete(root);
        session_free(&ss);
        return VC_EXIT_CHECK;
    }
    /* turns and wire at the final optimum, against all profiles (paper 2.6) */
    const optimum *best = first_ok(last);
    double Vmax = d->limits.voltage_peak_max_V > 0 ? d->limits.voltage_peak_max_V : d->drive.supply_V;
    double Imax = d->limits.current_peak_max_A > 0 ? d->limits.current_peak_max_A : d->drive.current_max_A;
    char wpath[VC_PATH_MAX];
    snprintf(wpath, sizeof wpath, "%s", d->files.wire); /* resolved at load */
    vc_wire_table wt;
    vc_wire_choice wc;
    rc = VC_EXIT_OK;
    st = vc_wire_table_load(wpath, &wt, &err);
    if (st == VC_OK) {
        st = vc_wire_choose(s_last, best->pt.h_b_m, best->pt.l_b_m, &wt, Vmax, Imax,
                            d->optim.wire_fill_min, &wc, &err);
        vc_wire_table_clear(&wt);
        if (st == VC_OK || st == VC_ERR_CHECK) {
            fprintf(hum, "wire and turns at the optimum for %.4g V / %.4g A: %.3g mm x %d turns: R %.4g ohm, "
                         "Kf %.4g N/A, L %.4g mH (estimate), V_peak %.4g V, I_peak %.4g A, j_rms %.3g A/mm2, "
                         "P_j %.3g W, margin %.1f %%, space factor %.2f\n",
                    Vmax, Imax, wc.d_m * 1e3, wc.N, wc.R_ohm, wc.Kf_N_per_A, wc.L_H * 1e3, wc.V_peak_V,
                    wc.I_peak_A, wc.j_rms_A_per_m2 * 1e-6, wc.P_j_mean_W, 100 * wc.margin, wc.space_factor);
            cJSON *jw = cJSON_AddObjectToObject(root, "wire");
            vc_cli_json_num(jw, "wire_d_m", wc.d_m);
            vc_cli_json_num(jw, "wire_d_overall_m", wc.d_overall_m);
            vc_cli_json_num(jw, "N_turns", wc.N);
            vc_cli_json_num(jw, "R_ohm", wc.R_ohm);
            vc_cli_json_num(jw, "Kf_N_per_A", wc.Kf_N_per_A);
            vc_cli_json_num(jw, "L_H", wc.L_H);
            vc_cli_json_num(jw, "V_peak_V", wc.V_peak_V);
            vc_cli_json_num(jw, "i_peak_A", wc.I_peak_A);
            vc_cli_json_num(jw, "j_rms_A_per_mm2", wc.j_rms_A_per_m2 * 1e-6);
            vc_cli_json_num(jw, "P_j_mean_W", wc.P_j_mean_W);
            vc_cli_json_num(jw, "margin", wc.margin);
            cJSON_AddBoolToObject(jw, "feasible", wc.margin >= 0);
            if (st == VC_ERR_CHECK) {
                fprintf(stderr, "vcoil: warning: %s\n", err.msg);
                st = VC_OK;
            }
        }
    }
    if (st == VC_OK && d->coil.turns > 0) {
        /* the design's own wire and turns at its own geometry (the paper's case: 0.33 mm, 218) */
        vc_wire_choice pc;
        st = vc_wire_eval(s_last, d->coil.height_m, d->coil.thickness_m, d->coil.wire_diameter_m,
                          d->coil.wire_diameter_m, d->coil.turns, Vmax, Imax, 0, &pc, &err);
        if (st == VC_OK) {
            fprintf(hum, "the design's coil (h_b %.4g mm, l_b %.4g mm, %.3g mm x %d turns): V_peak %.4g V, "
                         "I_peak %.4g A -> %s for %.4g V / %.4g A\n",
                    d->coil.height_m * 1e3, d->coil.thickness_m * 1e3, d->coil.wire_diameter_m * 1e3,
                    d->coil.turns, pc.V_peak_V, pc.I_peak_A, pc.margin >= 0 ? "feasible" : "NOT feasible",
                    Vmax, Imax);
            cJSON *jd = cJSON_AddObjectToObject(root, "design_coil");
            vc_cli_json_num(jd, "N_turns", pc.N);
            vc_cli_json_num(jd, "wire_d_m", pc.d_m);
            vc_cli_json_num(jd, "V_peak_V", pc.V_peak_V);
            vc_cli_json_num(jd, "i_peak_A", pc.I_peak_A);
            vc_cli_json_num(jd, "margin", pc.margin);
            cJSON_AddBoolToObject(jd, "feasible", pc.margin >= 0);
        }
    }
    if (st == VC_OK && o.plot && !o.pareto)
        st = plot_map(o.plot, s_last, &p, &lim, last, &err);
    if (st == VC_OK && o.history)
        st = plot_history(o.history, last, &err);
    double m_free = best->pt.act.mass_kg;
    clear_opts(last);
    vc_sizing_free(&s_last);
    if (st != VC_OK) {
        cJSON_Delete(root);
        session_free(&ss);
        return vc_cli_fail(&err);
    }
    if (o.pareto) {
        cJSON_Delete(root);
        rc = do_pareto(&ss, &c, &o, &p, &lim, fmax(m_free, 1e-6));
        session_free(&ss);
        return rc;
    }
    session_free(&ss);
    if (c.json)
        return vc_cli_print_json(root);
    cJSON_Delete(root);
    return VC_EXIT_OK;
}
