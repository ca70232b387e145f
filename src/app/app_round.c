/* app_round.c - `vcoil fem` and `vcoil fem --stroke` for round actuators
 * (docs/round.md): one axisymmetric solve with its field map, and the text and JSON of
 * the stroke (the device's vc_device_round_stroke: Bl(x), Le(x), Klippel's limits). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

vc_status vc_app_round_fem(const vc_design *d, const vc_app_fem_opts *o, vc_app_round_result *r,
                           vc_error *err)
{
    memset(r, 0, sizeof *r);
    r->position_m = o->position_m;
    r->magnet_T_K = d->magnet.temperature_K;
    r->hcj_A_per_m = vc_design_magnet_hcj(d);
    double z; /* from the field's centre, the engine's */
    vc_status st = vc_device_round_geom_check(d, err);
    if (st == VC_OK)
        st = vc_device_field_position(d, o->position_m, &z, err);
    r->rest_offset_m = z - o->position_m;
    if (st == VC_OK)
        st = vc_fem_round_solve(d, z, o->current_design, o->current_A, &r->out, err);
    if (st != VC_OK || (!o->vtk && !o->plot))
        return st;
    /* the field map of the same operating point (one more coupled solve, fem_axi_map.c) */
    vc_fem_round_map map;
    if ((st = vc_fem_round_map_solve_vtu(d, z, r->out.current_A, 160, 200, &map,
                                         o->vtk, err)) != VC_OK)
        return st;
    if (o->plot) {
        char title[160];
        snprintf(title, sizeof title, "|B| and flux lines (2 pi r A_phi), coil at %.3g mm, %.3g A",
                 o->position_m * 1e3, r->out.current_A);
        st = vc_fem_round_plot_map(&map, o->plot, title, err);
    }
    vc_fem_round_map_free(&map);
    return st;
}

void vc_app_round_fem_render_text(FILE *hum, const char *design, const vc_app_round_result *r)
{
    const vc_fem_round_out *o = &r->out;
    fprintf(hum, "FEM of %s (round, axisymmetric (r, z), %d nodes, %d triangles; mesh %.3f s, "
                 "solve %.3f s)\n",
            design, o->nodes, o->triangles, o->mesh_s, o->solve_s);
    fprintf(hum, "  Newton                   %d iterations, relative residual %.2e\n",
            o->newton_iterations, o->residual);
    fprintf(hum, "  gap field                mean B_r over the coil %.4f T, at its centre %.4f T\n",
            o->B_gap_mean_T, o->B_gap_center_T);
    fprintf(hum, "  iron                     peak |B| away from corners %.3f T\n", o->B_iron_max_T);
    fprintf(hum, "  Bl (Kf)                  %.4f N/A with %.0f turns, coil at %.3g mm from rest "
                 "(%+.3f mm from the field's centre)\n",
            o->Kf_N_per_A, o->turns, r->position_m * 1e3, (r->position_m + r->rest_offset_m) * 1e3);
    fprintf(hum, "  inductance Le            incremental dpsi/di %.4g mH at %.4g A (%.4g mH at 0 A)\n",
            o->L_incremental_H * 1e3, o->current_A, o->L_incremental_0_H * 1e3);
    fprintf(hum, "                           frozen secant %.4g mH (energy), %.4g mH (flux linkage)\n",
            o->L_H * 1e3, o->L_flux_H * 1e3);
    if (o->current_A != 0.0)
        fprintf(hum, "  force at %-8.4g A       %.4f N (Lorentz), %.4f N (Maxwell stress, %+.2f %%)\n",
                o->current_A, o->force_N, o->force_stress_N,
                100 * (o->force_stress_N / o->force_N - 1));
    vc_app_demag_fields mf = {o->H_magnet_reverse_A_per_m, {o->H_magnet_reverse_xy_m[0], o->H_magnet_reverse_xy_m[1]},
                              o->H_magnet_far_reverse_A_per_m, {o->H_magnet_far_reverse_xy_m[0], o->H_magnet_far_reverse_xy_m[1]},
                              r->hcj_A_per_m, r->magnet_T_K};
    vc_app_demag_line(hum, &mf);
}

cJSON *vc_app_round_fem_render_json(const vc_app_round_result *r)
{
    const vc_fem_round_out *o = &r->out;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "kind", "round");
    vc_app_json_num(j, "nodes", o->nodes);
    vc_app_json_num(j, "triangles", o->triangles);
    vc_app_json_num(j, "newton_iterations", o->newton_iterations);
    vc_app_json_num(j, "residual", o->residual);
    vc_app_json_num(j, "position_m", r->position_m);
    vc_app_json_num(j, "rest_offset_m", r->rest_offset_m);
    vc_app_json_num(j, "turns", o->turns);
    vc_app_json_num(j, "current_A", o->current_A);
    vc_app_json_num(j, "B_gap_mean_T", o->B_gap_mean_T);
    vc_app_json_num(j, "B_gap_center_T", o->B_gap_center_T);
    vc_app_json_num(j, "B_iron_max_T", o->B_iron_max_T);
    vc_app_json_num(j, "force_N", o->force_N);
    vc_app_json_num(j, "force_stress_N", o->force_stress_N);
    vc_app_json_num(j, "Kf_N_per_A", o->Kf_N_per_A);
    vc_app_json_num(j, "L_H", o->L_H);
    vc_app_json_num(j, "L_flux_H", o->L_flux_H);
    vc_app_json_num(j, "L_incremental_H", o->L_incremental_H);
    vc_app_json_num(j, "L_incremental_0_H", o->L_incremental_0_H);
    vc_app_json_num(j, "psi_Wb", o->psi_Wb);
    vc_app_json_num(j, "psi_magnet_Wb", o->psi_magnet_Wb);
    vc_app_demag_fields mf = {o->H_magnet_reverse_A_per_m, {o->H_magnet_reverse_xy_m[0], o->H_magnet_reverse_xy_m[1]},
                              o->H_magnet_far_reverse_A_per_m, {o->H_magnet_far_reverse_xy_m[0], o->H_magnet_far_reverse_xy_m[1]},
                              r->hcj_A_per_m, r->magnet_T_K};
    vc_app_demag_json(j, &mf);
    vc_app_json_num(j, "mesh_s", o->mesh_s);
    vc_app_json_num(j, "solve_s", o->solve_s);
    return j;
}

vc_status vc_app_round_stroke(const vc_design *d, const vc_app_stroke_opts *o,
                              vc_device_round_stroke_result *r, vc_error *err)
{
    vc_device_stroke_opts so = vc_app_stroke_lib_opts(o);
    return vc_device_round_stroke(d, &so, r, err);
}

void vc_app_round_stroke_render_text(FILE *hum, const char *design,
                                     const vc_device_round_stroke_result *r)
{
    fprintf(hum, "Bl(x), Le(x) of %s (round, %.0f turns, %d positions; x from rest, the coil at x "
                 "%+.3f mm from the field's centre)\n", design, r->turns, r->n, r->rest_offset_m * 1e3);
    fprintf(hum, "  %9s %9s %10s %10s %10s %10s %10s %10s %10s %12s\n", "x (mm)", "i (A)",
            "F (N)", "F_st (N)", "Bl (N/A)", "F/i (N/A)", "Le (mH)", "Le(i) mH", "secant mH",
            "F_rel (N)");
    for (int i = 0; i < r->n; i++)
        fprintf(hum, "  %9.3f %9.4f %10.4f %10.4f %10.4f %10.4f %10.4f %10.4f %10.4f %12.5f\n",
                r->x_m[i] * 1e3, r->i_A[i], r->F_N[i], r->F_stress_N[i], r->Bl_N_per_A[i],
                r->Bl_i_N_per_A[i], r->Le_H[i] * 1e3, r->Le_i_H[i] * 1e3, r->L_secant_H[i] * 1e3,
                r->F_rel_N[i]);
    fprintf(hum, "  Bl: the magnets' (small signal), F/i: Bl(x, i) at the stroke's current; Le: "
                 "dpsi/di at 0 A, Le(i) at the current; secant: the coil alone with the iron "
                 "frozen at the magnets' point\n");
    char a[32], b[32], c[32], e[32];
    vc_app_limit_mm(a, sizeof a, r->X_Bl_lo_m);
    vc_app_limit_mm(b, sizeof b, r->X_Bl_hi_m);
    vc_app_limit_mm(c, sizeof c, r->X_L_lo_m);
    vc_app_limit_mm(e, sizeof e, r->X_L_hi_m);
    fprintf(hum, "  X_Bl (Bl at 82 %% of %.4f N/A)   %s and %s\n", r->Bl_N_per_A[r->i0], a, b);
    fprintf(hum, "  X_L  (Le changed by 10 %%)        %s and %s\n", c, e);
    vc_app_limit_mm(a, sizeof a, r->x_sym_m);
    fprintf(hum, "  symmetry point of Bl(x)          %s\n", a);
}

cJSON *vc_app_round_stroke_render_json(const vc_device_round_stroke_result *r)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "kind", "round");
    vc_app_json_num(j, "turns", r->turns);
    vc_app_json_num(j, "rest_offset_m", r->rest_offset_m);
    vc_app_json_num(j, "X_Bl_lo_m", r->X_Bl_lo_m);
    vc_app_json_num(j, "X_Bl_hi_m", r->X_Bl_hi_m);
    vc_app_json_num(j, "X_L_lo_m", r->X_L_lo_m);
    vc_app_json_num(j, "X_L_hi_m", r->X_L_hi_m);
    vc_app_json_num(j, "x_sym_m", r->x_sym_m);
    cJSON *pts = cJSON_AddArrayToObject(j, "points");
    for (int i = 0; i < r->n; i++) {
        cJSON *p = cJSON_CreateObject();
        vc_app_json_num(p, "x_m", r->x_m[i]);
        vc_app_json_num(p, "i_A", r->i_A[i]);
        vc_app_json_num(p, "force_N", r->F_N[i]);
        vc_app_json_num(p, "force_stress_N", r->F_stress_N[i]);
        vc_app_json_num(p, "Kf_N_per_A", r->Bl_N_per_A[i]);
        vc_app_json_num(p, "L_H", r->Le_H[i]);
        vc_app_json_num(p, "L_incremental_H", r->Le_i_H[i]);
        vc_app_json_num(p, "Bl_i_N_per_A", r->Bl_i_N_per_A[i]);
        vc_app_json_num(p, "L_secant_H", r->L_secant_H[i]);
        vc_app_json_num(p, "F_reluctance_N", r->F_rel_N[i]);
        cJSON_AddItemToArray(pts, p);
    }
    return j;
}

void vc_app_round_current_render_text(FILE *hum, const char *design,
                                      const vc_device_current_result *r)
{
    fprintf(hum, "F(i) of %s (%s, coil at %.3g mm; magnets' Bl %.4f N/A)\n", design,
            r->flat ? "flat, half model" : "round", r->position_m * 1e3, r->Bl0_N_per_A);
    fprintf(hum, "  %9s %10s %10s %12s %12s\n", "i (A)", "F (N)", "F_st (N)", "F/i (N/A)",
            "Le(i) (mH)");
    for (int k = 0; k < r->n; k++)
        fprintf(hum, "  %9.4f %10.4f %10.4f %12.4f %12.4f\n", r->i_A[k], r->F_N[k],
                r->F_stress_N[k], r->Bl_eff_N_per_A[k], r->Le_H[k] * 1e3);
}

cJSON *vc_app_round_current_render_json(const vc_device_current_result *r)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "kind", r->flat ? "flat" : "round");
    vc_app_json_num(j, "position_m", r->position_m);
    vc_app_json_num(j, "Kf_N_per_A", r->Bl0_N_per_A);
    cJSON *pts = cJSON_AddArrayToObject(j, "points");
    for (int k = 0; k < r->n; k++) {
        cJSON *p = cJSON_CreateObject();
        vc_app_json_num(p, "i_A", r->i_A[k]);
        vc_app_json_num(p, "force_N", r->F_N[k]);
        vc_app_json_num(p, "force_stress_N", r->F_stress_N[k]);
        vc_app_json_num(p, "Bl_eff_N_per_A", r->Bl_eff_N_per_A[k]);
        vc_app_json_num(p, "L_incremental_H", r->Le_H[k]);
        cJSON_AddItemToArray(pts, p);
    }
    return j;
}
