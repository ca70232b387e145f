/* app_fem.c - the magnetostatic solve of a design (paper 2.5.2) with its figures and Kf
 * over the stroke (paper Fig. 16, the device's vc_device_stroke) and the sweep of a design
 * key (src/size's vc_size_fem_sweep); their text and JSON (the sweep's: app_fem_sweep.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "size/size.h"
#include "core/consts.h"
#include "core/csv.h"
#include "plot/plot.h"
#include "core/units.h"

void vc_app_fem_opts_default(vc_app_fem_opts *o)
{
    memset(o, 0, sizeof *o);
    o->symmetry = -1;
}

/* The device's request for o (device.h). */
static vc_device_fem_req fem_req(const vc_app_fem_opts *o)
{
    return (vc_device_fem_req){.symmetry = o->symmetry, .current_A = o->current_A,
                               .current_design = o->current_design, .position_m = o->position_m,
                               .log = o->log, .log_user = o->log_user};
}

static vc_status fem_inputs(const vc_design *d, const vc_app_fem_opts *o, vc_actuator_params *p,
                            vc_actuator *a, vc_fem_actuator_in *in, char *iron, size_t iron_size,
                            vc_error *err)
{
    vc_device_fem_req q = fem_req(o);
    return vc_device_fem_request(d, &q, p, a, in, iron, iron_size, err);
}

vc_status vc_app_fem_sweep(vc_design_file *df, const vc_app_fem_sweep_opts *o,
                           vc_size_fem_sweep_result *r, vc_error *err)
{
    vc_size_fem_sweep_opts so = {fem_req(&o->fem), o->sw, o->set_index, o->csv, o->plot, o->jobs};
    return vc_size_fem_sweep(df, &so, r, err);
}

/* dpsi/di at the solve's current in the quarter model too: the device's (device.h). */
static vc_status quarter_incremental(const vc_design *d, vc_app_fem_result *r, vc_error *err)
{
    return vc_device_quarter_incremental(d, &r->in, &r->out, err);
}

vc_status vc_app_fem(const vc_design *d, const vc_app_fem_opts *o, vc_app_fem_result *r,
                     vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_fem_actuator *act = NULL;
    char iron[600];
    r->position_m = o->position_m;
    vc_status st = vc_device_rest_offset(d, &r->rest_offset_m, err);
    if (st == VC_OK)
        st = fem_inputs(d, o, &r->p, &r->a, &r->in, iron, sizeof iron, err);
    if (st == VC_OK) {
        if (o->log) {
            char msg[VC_DESIGN_STR + 100], lin[40];
            snprintf(lin, sizeof lin, "linear mu_r %g", d->iron.mu_r);
            snprintf(msg, sizeof msg, "fem: meshing and solving the %s model (%s iron, %s boundary)...",
                     vc_symmetry_str(r->in.geom.symmetry), d->iron.mu_r > 0 ? lin : d->iron.material,
                     r->in.open_boundary ? "open" : "box");
            o->log(0, msg, o->log_user);
        }
        st = vc_fem_actuator_solve(&r->in, &r->out, &act, o->log, o->log_user, err);
    }
    if (st == VC_OK && o->vtk)
        st = vc_fem_write_vtu(act, o->vtk, err);
    if (st == VC_OK && o->plot) {
        char title[200];
        snprintf(title, sizeof title, "|B| and flux lines, %s model, %.4g mm iron%s",
                 vc_symmetry_str(r->in.geom.symmetry), d->iron.thickness_m * 1e3,
                 r->in.current_A != 0 && r->in.geom.symmetry != VC_SYM_QUARTER ? ", with coil current"
                                                                              : ", magnets");
        st = vc_fem_plot_field(o->plot, act, &r->in.geom, title, err);
    }
    /* an endless row, one magnet of thickness D per gap e: zero net H around a period
     * and flux continuity give B = Br / (1 + mu_rec e / D) (tests/test_fem_multikey.c) */
    r->B_row_T = vc_design_magnet_br(d) / (1 + d->magnet.mu_rec * r->a.e_m / r->a.D_m);
    r->magnet_T_K = d->magnet.temperature_K;
    r->hcj_A_per_m = vc_design_magnet_hcj(d);
    if (st == VC_OK)
        st = quarter_incremental(d, r, err);
    r->in.iron_path = NULL;
    if (st == VC_OK && o->keep_act)
        r->act = act;
    else
        vc_fem_actuator_free(&act);
    return st;
}

static void render_row(FILE *fp, const vc_app_fem_result *r)
{
    const vc_fem_actuator_out *out = &r->out;
    fprintf(fp, "  per key                  %3s %9s %11s %11s %9s\n", "k", "x mm", "<Bx> T", "Bx ctr T",
            "Kf N/A");
    for (int k = 0; k < out->n_keys; k++)
        fprintf(fp, "                           %3d %9.3f %11.4f %11.4f %9.4f\n", k,
                out->key[k].x_center_m * 1e3, out->key[k].B_gap_mean_T, out->key[k].B_gap_center_T,
                out->key[k].Kf_N_per_A);
}

void vc_app_fem_render_text(FILE *hum, const char *design, const vc_app_fem_result *r)
{
    const vc_fem_actuator_out *o = &r->out;
    const vc_fem_actuator_in *in = &r->in;
    int row = o->n_keys > 1;
    char row_txt[96] = "";
    if (row)
        snprintf(row_txt, sizeof row_txt, ", a row of %d keys sharing their magnets", o->n_keys);
    fprintf(hum, "FEM of %s (%s model%s, %d nodes, %d triangles; mesh %.3f s, solve %.3f s)\n", design,
            vc_symmetry_str(in->geom.symmetry), row_txt, o->nodes, o->triangles, o->mesh_s, o->solve_s);
    fprintf(hum, "  coil position            %+.3f mm from rest, %+.3f mm from the field's centre "
                 "(coil.rest_offset %+.3f mm)\n",
            r->position_m * 1e3, in->geom.position * 1e3, r->rest_offset_m * 1e3);
    fprintf(hum, "  Newton                   %d iterations, relative residual %.2e\n", o->newton_iterations,
            o->residual);
    fprintf(hum, "  gap field                %smean Bx over the upper bundle %.4f T, at its centre %.4f T\n",
            row ? "middle key: " : "", o->B_gap_mean_T, o->B_gap_center_T);
    if (row)
        fprintf(hum, "                           endless-row circuit Br/(1 + mu_rec e/D) %.4f T (one key with "
                     "iron walls: %.4f T)\n",
                r->B_row_T, r->a.B_T);
    else
        fprintf(hum, "                           analytic (%s, ideal iron) %.4f T: FEM is %.1f %% lower\n",
                vc_b_formula_str(r->p.b_formula), r->a.B_T, 100 * (1 - o->B_gap_mean_T / r->a.B_T));
    fprintf(hum, "  iron |B|                 wall section at y = 0: %.3f T (mesh-independent)\n", o->B_wall_mid_T);
    fprintf(hum, "                           peak %.3f T at (%.2f, %.2f) mm, more than %.3g mm from corners and junctions (mesh-independent)\n",
            o->B_iron_far_max_T, o->B_iron_far_max_xy_m[0] * 1e3, o->B_iron_far_max_xy_m[1] * 1e3,
            in->corner_exclude_m * 1e3);
    fprintf(hum, "                           peak element %.3f T at (%.2f, %.2f) mm (grows with refinement at corners)\n",
            o->B_iron_max_T, o->B_iron_max_xy_m[0] * 1e3, o->B_iron_max_xy_m[1] * 1e3);
    fprintf(hum, "  force constant Kf        %.4f N/A (%sN = %.0f, l = %.4g mm)\n", o->Kf_N_per_A,
            row ? "middle key's coil; " : "", in->turns, in->length_m * 1e3);
    if (isfinite(o->Kf_end_N_per_A))
        fprintf(hum, "                           along the key %.4f N/A (x %.4f: the nested turns' "
                     "straight parts against the magnets' length, and the ends' fringe)\n",
                o->Kf_end_N_per_A, o->Kf_end_factor);
    fprintf(hum, "                           %sLorentz %.4f N/A, Maxwell stress %.4f N/A\n",
            row ? "whole row, coils in series: " : "", o->Kf_lorentz_N_per_A, o->Kf_stress_N_per_A);
    if (in->current_A != 0) {
        char label[64];
        snprintf(label, sizeof label, "force at %.4g A", in->current_A);
        fprintf(hum, "  %-24s %.4f N (Lorentz), %.4f N (Maxwell stress)\n", label, o->force_N,
                o->force_stress_N);
    }
    fprintf(hum, "  inductance L             %s%.4f mH (flux linkage), %.4f mH (energy); analytic estimate %.4f mH\n",
            row ? "whole row in series: " : "", o->L_H * 1e3, o->L_energy_H * 1e3, r->a.L_H * 1e3);
    /* the end turns and dpsi/di (docs/fem.md, "Inductance"); Table 2 measured 10.64 mH */
    fprintf(hum, "                           with the end turns (+%.4f mH): %.4f mH secant, %.4f mH "
                 "incremental dpsi/di (active length %.4f mH); Table 2 measured 10.64 mH\n",
            o->L_end_H * 1e3, o->L_total_H * 1e3, o->L_incremental_total_H * 1e3,
            o->L_incremental_H * 1e3);
    fprintf(hum, "                           flux linkage: coil %.5g Wb, magnets' part %.3g Wb (removed)\n",
            o->flux_linkage_coil_Wb, o->flux_linkage_magnet_Wb);
    vc_app_demag_fields mf = {o->H_magnet_reverse_A_per_m, {o->H_magnet_reverse_xy_m[0], o->H_magnet_reverse_xy_m[1]},
                              o->H_magnet_far_reverse_A_per_m, {o->H_magnet_far_reverse_xy_m[0], o->H_magnet_far_reverse_xy_m[1]},
                              r->hcj_A_per_m, r->magnet_T_K};
    vc_app_demag_line(hum, &mf);
    if (row)
        render_row(hum, r);
}

static void add_xy(cJSON *j, const char *key, const double xy[2])
{
    cJSON *a = cJSON_AddArrayToObject(j, key);
    cJSON_AddItemToArray(a, cJSON_CreateNumber(xy[0]));
    cJSON_AddItemToArray(a, cJSON_CreateNumber(xy[1]));
}

cJSON *vc_app_fem_render_json(const vc_app_fem_result *r)
{
    const vc_fem_actuator_out *o = &r->out;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "symmetry", vc_symmetry_str(r->in.geom.symmetry));
    /* the position from rest (the profiles' convention) and from the field's centre */
    vc_app_json_num(j, "position_m", r->position_m);
    vc_app_json_num(j, "position_centre_m", r->in.geom.position);
    vc_app_json_num(j, "rest_offset_m", r->rest_offset_m);
    cJSON_AddNumberToObject(j, "nodes", o->nodes);
    cJSON_AddNumberToObject(j, "triangles", o->triangles);
    cJSON_AddNumberToObject(j, "newton_iterations", o->newton_iterations);
#define F(m) VC_APP_JSON_MEMBER(vc_fem_actuator_out, m)
    static const vc_app_json_field gap[] = {F(residual), F(B_gap_mean_T), F(B_gap_center_T)};
    vc_app_json_fields(j, o, gap, sizeof gap / sizeof gap[0]);
    vc_app_json_num(j, "B_gap_analytic_T", r->a.B_T);
    vc_app_json_num(j, "B_iron_max_T", o->B_iron_max_T);
    add_xy(j, "B_iron_max_xy_m", o->B_iron_max_xy_m);
    vc_app_json_num(j, "B_iron_far_max_T", o->B_iron_far_max_T);
    add_xy(j, "B_iron_far_max_xy_m", o->B_iron_far_max_xy_m);
    vc_app_json_num(j, "B_wall_mid_T", o->B_wall_mid_T);
    vc_app_json_num(j, "current_A", r->in.current_A);
    static const vc_app_json_field forces[] = {
        F(force_N),          F(force_stress_N),
        F(Kf_lorentz_N_per_A), F(Kf_stress_N_per_A), F(L_H),
        F(L_energy_H),       F(flux_linkage_Wb), F(L_end_H),
        F(L_total_H),        F(L_incremental_H), F(L_incremental_total_H),
        F(flux_linkage_magnet_Wb), F(flux_linkage_coil_Wb)};
#undef F
    vc_app_json_fields(j, o, forces, sizeof forces / sizeof forces[0]);
    vc_app_json_num(j, "N_turns", r->in.turns);
    /* SPEC "Third wave": Kf_N_per_A is the force constant with the end effect along the
     * key (the plant's), Kf_planar_N_per_A the planar one (a row of keys: planar) */
    vc_app_json_num(j, "Kf_N_per_A", vc_fem_kf_along_key(&r->out));
    vc_app_json_num(j, "Kf_planar_N_per_A", o->Kf_N_per_A);
    vc_app_json_num(j, "Kf_end_factor", o->Kf_end_factor);
    vc_app_demag_fields mf = {o->H_magnet_reverse_A_per_m, {o->H_magnet_reverse_xy_m[0], o->H_magnet_reverse_xy_m[1]},
                              o->H_magnet_far_reverse_A_per_m, {o->H_magnet_far_reverse_xy_m[0], o->H_magnet_far_reverse_xy_m[1]},
                              r->hcj_A_per_m, r->magnet_T_K};
    vc_app_demag_json(j, &mf);
    cJSON_AddNumberToObject(j, "n_keys", o->n_keys > 1 ? o->n_keys : 1);
    if (o->n_keys > 1) {
        cJSON *ks = cJSON_AddArrayToObject(j, "keys");
        for (int k = 0; k < o->n_keys; k++) {
            cJSON *q = cJSON_CreateObject();
            vc_app_json_num(q, "x_center_m", o->key[k].x_center_m);
            vc_app_json_num(q, "B_gap_mean_T", o->key[k].B_gap_mean_T);
            vc_app_json_num(q, "B_gap_center_T", o->key[k].B_gap_center_T);
            vc_app_json_num(q, "Kf_N_per_A", o->key[k].Kf_N_per_A);
            cJSON_AddItemToArray(ks, q);
        }
    }
    vc_app_json_num(j, "mesh_s", o->mesh_s);
    vc_app_json_num(j, "solve_s", o->solve_s);
    return j;
}

vc_device_stroke_opts vc_app_stroke_lib_opts(const vc_app_stroke_opts *o)
{
    return (vc_device_stroke_opts){fem_req(&o->fem), o->x_from_m, o->x_to_m, o->steps, o->csv, o->plot,
                                   o->zero_current, o->jobs, o->remesh};
}

vc_status vc_app_stroke(const vc_design *d, const vc_app_stroke_opts *o, vc_device_stroke_result *r,
                        vc_error *err)
{
    vc_device_stroke_opts so = vc_app_stroke_lib_opts(o);
    return vc_device_stroke(d, &so, r, err);
}

/* Klippel's limits referred to the rest position (vc_fem_klippel). */
static void stroke_limits_text(FILE *hum, const vc_device_stroke_result *r)
{
    const vc_fem_klippel *k = &r->klippel;
    char a[32], b[32];
    vc_app_limit_mm(a, sizeof a, k->X_Bl_lo_m);
    vc_app_limit_mm(b, sizeof b, k->X_Bl_hi_m);
    fprintf(hum, "  X_Bl (Kf at 82 %% of %.4f N/A at %.3g mm)   %s and %s\n", r->Kf_N_per_A[r->i0],
            r->x_m[r->i0] * 1e3, a, b);
    vc_app_limit_mm(a, sizeof a, k->X_L_lo_m);
    vc_app_limit_mm(b, sizeof b, k->X_L_hi_m);
    fprintf(hum, "  X_L  (Le changed by 10 %%)                   %s and %s\n", a, b);
    vc_app_limit_mm(a, sizeof a, k->x_sym_m);
    fprintf(hum, "  symmetry point of Kf(x)                     %s\n", a);
}

void vc_app_stroke_render_text(FILE *hum, const char *design, const vc_device_stroke_result *r)
{
    int n = r->n, imax = r->imax;
    const double *x = r->x_m, *kf = r->Kf_N_per_A;
    fprintf(hum, "Kf over the stroke of %s (%s model, %.4g A through %.0f turns; paper Fig. 16)\n",
            design, r->symmetry, r->i_A[0], r->turns);
    fprintf(hum, "  x: from rest, + as the key goes down; x_c: from the field's centre "
                 "(x + coil.rest_offset, %+.3f mm)\n", r->rest_offset_m * 1e3);
    fprintf(hum, "  %8s %8s %10s %10s %10s %8s %10s %10s %11s\n", "x mm", "x_c mm", "F_N",
            "F_stress_N", "Kf_N/A", "Kf/max", "Le mH", "secant mH", "F_rel N");
    char b1[32], b2[32];
    for (int i = 0; i < n; i++) /* Kf = F / i is undefined at 0 A: "-" */
        fprintf(hum, "  %8.3f %8.3f %10.4f %10.4f %s %s %10.4f %10.4f %11.5f\n", x[i] * 1e3,
                r->x_centre_m[i] * 1e3, r->F_N[i],
                r->F_stress_N[i], vc_app_fmt(b1, sizeof b1, "%10.4f", kf[i], "-"),
                vc_app_fmt(b2, sizeof b2, "%7.2f%%", 100 * kf[i] / kf[imax], "- "),
                r->Le_H[i] * 1e3, r->L_secant_H[i] * 1e3, r->F_rel_N[i]);
    fprintf(hum, "  Le: dpsi/di at the stroke's current (active length; + the end turns for the "
                 "whole coil), secant: the frozen-permeability L\n");
    if (isfinite(kf[r->i0]))
        stroke_limits_text(hum, r);
    if (!isfinite(kf[imax])) {
        fprintf(hum, "  no Kf at %.4g A: F is the force without current (cogging)\n", r->i_A[0]);
        return;
    }
    double lo = r->x_limit_lo_m, hi = r->x_limit_hi_m;
    fprintf(hum, "  maximum Kf %.4f N/A at x = %.3f mm; loss at the ends %.2f %% (%.3g mm) and %.2f %% "
                 "(%.3g mm)\n",
            kf[imax], x[imax] * 1e3, 100 * r->loss_lo, x[0] * 1e3, 100 * r->loss_hi, x[n - 1] * 1e3);
    if (isfinite(lo) || isfinite(hi))
        fprintf(hum, "  82 %% stroke limit (Kf down to 82 %% of its maximum): %s%.3f mm and %s%.3f mm\n",
                isfinite(lo) ? "" : "beyond ", (isfinite(lo) ? lo : x[0]) * 1e3,
                isfinite(hi) ? "" : "beyond ", (isfinite(hi) ? hi : x[n - 1]) * 1e3);
    else
        fprintf(hum, "  82 %% stroke limit: not reached within %.3g..%.3g mm\n", x[0] * 1e3,
                x[n - 1] * 1e3);
}

cJSON *vc_app_stroke_render_json(const vc_device_stroke_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON *arr = cJSON_AddArrayToObject(root, "points");
    for (int i = 0; i < r->n; i++) {
        cJSON *j = cJSON_CreateObject();
        vc_app_json_num(j, "x_m", r->x_m[i]);
        vc_app_json_num(j, "x_centre_m", r->x_centre_m[i]);
        vc_app_json_num(j, "i_A", r->i_A[i]);
        vc_app_json_num(j, "F_N", r->F_N[i]);
        vc_app_json_num(j, "F_stress_N", r->F_stress_N[i]);
        vc_app_json_num(j, "Kf_N_per_A", r->Kf_N_per_A[i]);
        vc_app_json_num(j, "L_incremental_H", r->Le_H[i]);
        vc_app_json_num(j, "L_secant_H", r->L_secant_H[i]);
        vc_app_json_num(j, "F_reluctance_N", r->F_rel_N[i]);
        vc_app_json_num(j, "Kf_end_N_per_A", r->Kf_end_N_per_A[i]);
        cJSON_AddItemToArray(arr, j);
    }
    vc_app_json_num(root, "rest_offset_m", r->rest_offset_m);
    vc_app_json_num(root, "Kf_max_N_per_A", r->Kf_N_per_A[r->imax]);
    vc_app_json_num(root, "x_max_m", r->x_m[r->imax]);
    vc_app_json_num(root, "loss_x_min", r->loss_lo);
    vc_app_json_num(root, "loss_x_max", r->loss_hi);
    vc_app_json_num(root, "x_limit_lo_m", r->x_limit_lo_m); /* null when not reached */
    vc_app_json_num(root, "x_limit_hi_m", r->x_limit_hi_m);
    vc_app_json_num(root, "X_Bl_lo_m", r->klippel.X_Bl_lo_m);
    vc_app_json_num(root, "X_Bl_hi_m", r->klippel.X_Bl_hi_m);
    vc_app_json_num(root, "X_L_lo_m", r->klippel.X_L_lo_m);
    vc_app_json_num(root, "X_L_hi_m", r->klippel.X_L_hi_m);
    vc_app_json_num(root, "x_sym_m", r->klippel.x_sym_m);
    return root;
}
