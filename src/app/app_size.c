/* app_size.c - the size command around the library's sizing (size/size.h): the
 * profiles (vc_size_profiles), the E_j map and the convergence plot (size_plot.c), and
 * the text and JSON; the text and JSON of the sweeps and the Pareto front are app_size_sweep.c's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "core/consts.h"
#include "core/units.h"

typedef vc_size_session session;

/* One optimum with the figures the size JSON reports. */
typedef vc_size_optimum optimum;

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

vc_size_opts vc_app_size_lib_opts(const vc_app_size_opts *o)
{
    return (vc_size_opts){.optimizer = o->optimizer, .field_set = o->field_set, .field = o->field,
                          .log = o->log, .log_user = o->log_user,
                          .loop = vc_ctl_size_loop}; /* the current row with the loop's response */
}

vc_status vc_app_size(const vc_design_file *df, const vc_app_size_opts *o, vc_size_result *r,
                      vc_error *err)
{
    memset(r, 0, sizeof *r);
    const vc_design *d = &df->d;
    /* the plots are the flat problem's: refused, not given flat numbers, where the kind's
     * problem is another (the device's table) */
    if ((o->plot && vc_device_supports(d->actuator.kind, "size --plot", err) != VC_OK) ||
        (o->history && vc_device_supports(d->actuator.kind, "size --history", err) != VC_OK))
        return err->status;
    vc_status st = vc_size_profiles(&r->ss, df, o->profiles, o->n_profiles, err);
    vc_size_opts so = vc_app_size_lib_opts(o);
    if (st == VC_OK)
        st = vc_size(df, &so, r, err);
    if (st != VC_OK || !r->complete)
        return st;
    const vc_size_run *last = &r->run[r->n_runs - 1];
    if (o->plot)
        st = vc_size_plot_map(o->plot, last->s, &r->p, &r->lim, last->opt,
                              r->fem ? &r->fem->fem.pt : NULL, err);
    if (st == VC_OK && o->history)
        st = vc_size_plot_history(o->history, last->opt, err);
    if (st == VC_OK && o->write)
        st = vc_size_write(df, r, o->write, err);
    return st;
}

static void render_wire(FILE *hum, FILE *warn, const vc_size_result *r)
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
static void render_fem_round(FILE *hum, const vc_size_result *r)
{
    const vc_size_fem_result *f = r->fem;
    fprintf(hum, "FEM in the loop (docs/round.md, \"Sizing\"): Bl from the axisymmetric FEM instead "
                 "of the disc circuit\n");
    fprintf(hum, "  analytic optimum  height %.4f mm, depth %.4f mm: E_j %.5g J (circuit), %.5g J with "
                 "the FEM's Bl (%+.2f %% Bl)\n",
            f->analytic.h_b_m * 1e3, f->analytic.l_b_m * 1e3, f->analytic.E_total_J,
            f->E_fem_at_analytic_J, 100 * (f->kf_ratio_analytic - 1));
    fprintf(hum, "  FEM optimum       height %.4f mm, depth %.4f mm: E_j %.5g J; Bl at the field's "
                 "centre %.4g N/A (%+.2f %% against the circuit); moved %+.2f %% / %+.2f %%\n",
            f->fem.h_b_m * 1e3, f->fem.l_b_m * 1e3, f->fem.pt.E_total_J, f->fem.pt.act.Kf_N_per_A,
            100 * (f->fem.kf_ratio - 1), 100 * f->moved_h_b_rel, 100 * f->moved_l_b_rel);
    if (f->n_stroke > 0) /* the objective: Bl(x) along each profile's x(t) */
        fprintf(hum, "  E_j %.5g J with Bl(x) over the travel %.3g .. %.3g mm from rest (%.5g J with Bl at "
                     "the field's centre); Bl(x)/Bl(centre) >= %.4f, X_Bl %s\n",
                f->E_stroke_total_J, f->stroke_x_m[0] * 1e3, f->stroke_x_m[f->n_stroke - 1] * 1e3,
                f->E_centre_total_J, f->kf_stroke_min_ratio, isnan(f->x_bl_m) ? "beyond the travel" : "inside it");
    fprintf(hum, "  KKT residual (FEM gradients) %.2g, %s; %d iterations (%d accepted), %ld FEM "
                 "solves, %.2f s CPU\n",
            f->kkt_residual, f->status, f->iterations, f->accepted, f->fem_solves, f->cpu_s);
}

static void render_fem(FILE *hum, const vc_size_result *r)
{
    const vc_size_fem_result *f = r->fem;
    const vc_size_session *ss = &r->ss;
    if (r->round) {
        render_fem_round(hum, r);
        return;
    }
    fprintf(hum, "FEM in the loop (docs/sizing.md): Kf from the FEM instead of eq. 7, E_j with Kf(x) "
                 "along each profile's x(t), the wire and whole turns decisions\n");
    fprintf(hum, "  analytic optimum  h_b %.4g mm, l_b %.4g mm: E_j %.4g J (eq. 7), %.4g J with the "
                 "FEM's Kf (%+.1f %% Kf)\n",
            f->analytic.h_b_m * 1e3, f->analytic.l_b_m * 1e3, f->analytic.E_total_J,
            f->E_fem_at_analytic_J, 100 * (f->kf_ratio_analytic - 1));
    fprintf(hum, "  FEM optimum       h_b %.4g mm, l_b %.4g mm (continuous turns): E_j %.4g J (%+.1f %% Kf "
                 "against eq. 7); moved %+.1f %% / %+.1f %% from the analytic optimum\n",
            f->fem.h_b_m * 1e3, f->fem.l_b_m * 1e3, f->fem.pt.E_total_J, 100 * (f->fem.kf_ratio - 1),
            100 * f->moved_h_b_rel, 100 * f->moved_l_b_rel);
    fprintf(hum, "  written design    h_b %.4g mm, l_b %.4g mm, %.3g mm x %d turns (space factor %.3g; "
                 "%d wire problems solved): E_j %.4g J with Kf(x); %.4g J with the centre Kf alone\n",
            f->written.h_b_m * 1e3, f->written.l_b_m * 1e3, f->wire.d_m * 1e3, f->wire.N,
            f->wire.space_factor, f->wires_tried, f->E_stroke_total_J, f->E_centre_total_J);
    for (int k = 0; k < ss->np; k++)
        fprintf(hum, "    %-20s E_j %.4g J with Kf(x), %.4g J centre Kf\n", ss->names[k],
                f->E_j_stroke_J[k], f->E_centre_J[k]);
    fprintf(hum, "  KKT residual (FEM gradients) %.2g, %s; %d iterations (%d accepted), %ld FEM "
                 "solves, %.2f s CPU\n",
            f->kkt_residual, f->status, f->iterations, f->accepted, f->fem_solves, f->cpu_s);
    fprintf(hum, "  coil mass %.4g g; magnets D %.4g mm x %.4g mm (%.4g g); window %.4g mm; iron %.4g x "
                 "%.4g mm (%.4g g per key%s)\n",
            f->wire.mass_kg * 1e3, f->D_m * 1e3, f->magnet_height_m * 1e3,
            f->magnet_mass_kg * 1e3, f->window_m * 1e3, f->iron_thickness_m * 1e3,
            f->iron_height_m * 1e3, f->iron_mass_kg * 1e3, f->iron_chosen ? ", chosen" : "");
    if (f->iron_chosen)
        fprintf(hum, "  iron field %.2f %% of ideal iron's at the same geometry\n",
                100 * f->iron_field_ratio);
    if (f->n_stroke > 0) {
        fprintf(hum, "  travel %.3g .. %.3g mm: Kf(x)/Kf(0) >= %.4f, min/max %.4f; ", f->stroke_x_m[0] * 1e3,
                f->stroke_x_m[f->n_stroke - 1] * 1e3, f->kf_stroke_min_ratio, f->kf_stroke_rel_min);
        if (isnan(f->x_bl_m))
            fprintf(hum, "X_Bl (Kf at 82 %% of its largest) beyond the travel\n");
        else
            fprintf(hum, "X_Bl (Kf at 82 %% of its largest) %.3g mm from rest, inside the travel\n",
                    f->x_bl_m * 1e3);
    }
    fprintf(hum, "  wire %.3g mm x %d turns%s: R %.4g ohm, Kf %.4g N/A (FEM), V_peak %.4g V, "
                 "I_peak %.4g A\n",
            f->wire.d_m * 1e3, f->wire.N, f->wire_ok ? "" : " (outside the drive)", f->wire.R_ohm,
            f->wire.Kf_N_per_A, f->wire.V_peak_V, f->wire.I_peak_A);
    if (f->loop_rounds > 0) /* the current row with the loop's response (docs/sizing.md) */
        fprintf(hum, "  with the 1 kHz loop: I_peak %.4g A (x %.4f the open loop's; the transient's loop on the "
                     "written design %.4g A, %d runs)\n",
                f->i_peak_loop_A, f->loop_factor, f->i_peak_closed_A, f->loop_rounds);
}

static cJSON *fem_json(const vc_size_result *r)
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
    /* the written design's, with the centre Kf (E_j_J; round: Bl at the field's centre)
     * and with Kf(x) (the objective) */
    vc_app_json_num(j, "E_j_J", f->E_centre_total_J);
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
        vc_app_json_num(o, "E_j_J", f->E_centre_J[k]);
        vc_app_json_num(o, "E_j_stroke_J", f->E_j_stroke_J[k]);
        if (!r->round)
            vc_app_json_num(o, "E_j_wire_J", f->E_j_wire_J[k]);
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
    vc_app_json_num(j, "kf_stroke_min_ratio", f->kf_stroke_min_ratio);
    vc_app_json_num(j, "kf_stroke_rel_min", f->kf_stroke_rel_min);
    if (!isnan(f->x_bl_m))
        vc_app_json_num(j, "x_bl_m", f->x_bl_m);
    cJSON_AddBoolToObject(j, "x_bl_beyond_travel", isnan(f->x_bl_m));
    if (r->round) /* the cup is fixed: no magnet, iron or wire figures */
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
    cJSON *jd = cJSON_AddObjectToObject(j, "written");
    vc_app_json_num(jd, "h_b_m", f->written.h_b_m);
    vc_app_json_num(jd, "l_b_m", f->written.l_b_m);
    vc_app_json_num(jd, "E_j_stroke_J", f->E_stroke_total_J);
    vc_app_json_num(jd, "E_j_centre_J", f->E_centre_total_J);
    vc_app_json_num(jd, "mass_kg", f->wire.mass_kg);
    vc_app_json_num(jd, "max_violation", f->written.max_violation);
    vc_app_json_num(jd, "wires_tried", f->wires_tried);
    cJSON *jw = cJSON_AddObjectToObject(j, "wire");
    vc_app_json_num(jw, "wire_d_m", f->wire.d_m);
    vc_app_json_num(jw, "N_turns", f->wire.N);
    vc_app_json_num(jw, "R_ohm", f->wire.R_ohm);
    vc_app_json_num(jw, "V_peak_V", f->wire.V_peak_V);
    vc_app_json_num(jw, "i_peak_A", f->wire.I_peak_A);
    if (f->loop_rounds > 0) { /* the current row with the loop's response */
        vc_app_json_num(jw, "loop_factor", f->loop_factor);
        vc_app_json_num(jw, "i_peak_loop_A", f->i_peak_loop_A);
        vc_app_json_num(jw, "i_peak_closed_A", f->i_peak_closed_A);
    }
    vc_app_json_num(jw, "wire_d_overall_m", f->wire.d_overall_m);
    vc_app_json_num(jw, "space_factor", f->wire.space_factor);
    vc_app_json_num(jw, "margin", f->wire.margin);
    cJSON_AddBoolToObject(jw, "feasible", f->wire_ok);
    return j;
}

static double solver_difference(const vc_size_run *run)
{
    return fabs(run->opt[0].pt.E_total_J - run->opt[1].pt.E_total_J) /
           fmax(run->opt[0].pt.E_total_J, 1e-300);
}

/* The design's own coil (round.coil_height, round.coil_depth) in problem s. */
static void round_design_coil(FILE *hum, const vc_size_result *r, const vc_sizing *s, int profile)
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

void vc_app_size_render_text(FILE *hum, FILE *warn, const vc_size_result *r)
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
        const vc_size_run *run = &r->run[k];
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

static void wire_json(cJSON *root, const vc_size_result *r)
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

cJSON *vc_app_size_render_json(const char *design, const vc_size_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", design);
    cJSON_AddStringToObject(root, "objective", vc_objective_kind_str(r->lim.objective));
    if (r->round)
        cJSON_AddStringToObject(root, "kind", "round");
    cJSON *jprof = cJSON_AddArrayToObject(root, "profiles");
    for (int k = 0; k < r->n_runs; k++) {
        const vc_size_run *run = &r->run[k];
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
