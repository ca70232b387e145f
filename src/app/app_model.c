/* app_model.c - the analytic actuator of paper 2.5 (eqs. 6-7) for a design; for a round
 * design the winding and the disc circuit (actuator_round.c, docs/round.md). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "app/app.h"

/* The round winding at the design's coil (whole turns, as the FEM and the device count)
 * and the disc circuit's Bl where it covers the magnet: `vcoil model` and `vcoil run`'s
 * round presizing (app_run_round.c) alike. */
static vc_status model_round(const vc_design *d, const vc_app_model_opts *o, vc_app_model_result *r,
                             vc_error *err)
{
    r->round = 1;
    double dep = d->round.coil_depth_m, hei = d->round.coil_height_m;
    vc_status st = vc_actuator_round_eval(d, dep, hei, 0, &r->w, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    vc_error e;
    vc_error_clear(&e);
    r->have_circuit = vc_actuator_round_circuit_eval(d, dep, hei, &r->w, NULL, NULL, &r->c, NULL,
                                                     NULL, &e) == VC_OK;
    if (!r->have_circuit)
        snprintf(r->circuit_note, sizeof r->circuit_note, "%.190s", e.msg);
    r->i_design_A = d->coil.j_design_A_per_m2 * r->w.A_bundle_m2 / r->w.N;
    if (o && o->have_current) {
        r->have_current = 1;
        r->current_A = o->current_A;
        r->j_bundle_A_per_m2 = o->current_A * r->w.N / r->w.A_bundle_m2;
        r->j_wire_A_per_m2 = o->current_A / r->w.A_wire_m2;
    }
    return VC_OK;
}

static cJSON *round_json(const vc_app_model_result *r)
{
    const vc_actuator_round *w = &r->w;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "kind", "round");
    vc_app_json_num(o, "N_turns", w->N);
    vc_app_json_num(o, "r_mean_m", w->r_mean_m);
    vc_app_json_num(o, "l_turn_m", w->l_turn_m);
    vc_app_json_num(o, "wire_length_m", w->wire_length_m);
    vc_app_json_num(o, "R_ohm", w->R_ohm);
    vc_app_json_num(o, "mass_cu_kg", w->mass_cu_kg);
    vc_app_json_num(o, "mass_kg", w->mass_kg);
    vc_app_json_num(o, "B_gap_T", r->have_circuit ? r->c.B_gap_T : (double)NAN);
    vc_app_json_num(o, "leakage_factor", r->have_circuit ? r->c.leakage_factor : (double)NAN);
    vc_app_json_num(o, "Kf_N_per_A", r->have_circuit ? r->c.Bl_N_per_A : (double)NAN);
    vc_app_json_num(o, "L_H", NAN); /* none analytic: vcoil fem's Le */
    vc_app_json_num(o, "i_design_A", r->i_design_A);
    if (r->have_current) {
        vc_app_json_num(o, "current_A", r->current_A);
        vc_app_json_num(o, "j_bundle_A_per_mm2", r->j_bundle_A_per_m2 * 1e-6);
        vc_app_json_num(o, "j_wire_A_per_mm2", r->j_wire_A_per_m2 * 1e-6);
    }
    return o;
}

static void round_text(FILE *fp, const char *path, const vc_app_model_result *r)
{
    const vc_actuator_round *w = &r->w;
    fprintf(fp, "round winding of %s (docs/round.md, \"Presizing\")\n", path);
    fprintf(fp, "  turns N                  %.6g, mean radius %.4g mm, wire %.4g m\n", w->N,
            w->r_mean_m * 1e3, w->wire_length_m);
    fprintf(fp, "  resistance R             %.6g ohm\n", w->R_ohm);
    fprintf(fp, "  moving mass              %.4g g copper, %.4g g total\n", w->mass_cu_kg * 1e3,
            w->mass_kg * 1e3);
    if (r->have_circuit)
        fprintf(fp, "  disc circuit             B_gap %.4g T, leakage factor %.3f, Bl %.4g N/A\n",
                r->c.B_gap_T, r->c.leakage_factor, r->c.Bl_N_per_A);
    else
        fprintf(fp, "  disc circuit             none for this magnet: Bl from vcoil fem\n");
    fprintf(fp, "  inductance               no analytic model: vcoil fem gives Le\n");
    fprintf(fp, "  at coil.j_design         i = %.4g A\n", r->i_design_A);
    if (r->have_current)
        fprintf(fp, "  at i = %-10.4g A        bundle %.4g A/mm2, copper %.4g A/mm2\n", r->current_A,
                r->j_bundle_A_per_m2 * 1e-6, r->j_wire_A_per_m2 * 1e-6);
}

vc_status vc_app_model(const vc_design *d, const vc_app_model_opts *o, vc_app_model_result *r,
                       vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_device_engines eng; /* the kind's circuit: the flat one or the disc (device.h) */
    vc_status st = vc_device_engines_of(d->actuator.kind, &eng, err);
    if (st != VC_OK)
        return st;
    if (eng.circuit == VC_DEVICE_CIRCUIT_DISC)
        return model_round(d, o, r, err);
    vc_actuator_params_from_design(d, &r->p, &r->h_b_m, &r->l_b_m);
    st = vc_actuator_eval(&r->p, r->h_b_m, r->l_b_m, &r->a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    if (o && o->have_current) {
        r->have_current = 1;
        r->current_A = o->current_A;
        vc_actuator_current_density(&r->a, o->current_A, &r->j_bundle_A_per_m2, &r->j_wire_A_per_m2);
    }
    return VC_OK;
}

cJSON *vc_app_model_render_json(const vc_app_model_result *r)
{
    if (r->round)
        return round_json(r);
    const vc_actuator *a = &r->a;
    const vc_actuator_params *p = &r->p;
    cJSON *o = cJSON_CreateObject();
    vc_app_json_num(o, "e_m", a->e_m);
    vc_app_json_num(o, "D_m", a->D_m);
    vc_app_json_num(o, "width_margin_m", a->width_margin_m);
    vc_app_json_num(o, "B_gap_T", a->B_T);
    cJSON_AddStringToObject(o, "B_formula", vc_b_formula_str(p->b_formula));
    vc_app_json_num(o, "N_turns", a->N);
    vc_app_json_num(o, "l_turn_m", a->l_turn_m);
    vc_app_json_num(o, "wire_length_m", a->wire_length_m);
    vc_app_json_num(o, "R_ohm", a->R_ohm);
    vc_app_json_num(o, "T_coil_K", p->temperature_K);
    vc_app_json_num(o, "mass_cu_kg", a->mass_cu_kg);
    vc_app_json_num(o, "mass_kg", a->mass_kg);
    vc_app_json_num(o, "Kf_N_per_A", a->Kf_N_per_A);
    vc_app_json_num(o, "L_H", a->L_H);
    cJSON_AddStringToObject(o, "L_model", "ideal-iron window: mu0 N^2 l (window + 2 h_b/3) / (e + 2 D/mu_rec)");
    vc_app_json_num(o, "R_over_Kf2_ohm_per_N2_A2", a->R_over_Kf2);
    vc_app_json_num(o, "i_per_N_A", a->i_per_N_A);
    vc_app_json_num(o, "i_design_A", a->i_design_A);
    vc_app_json_num(o, "j_design_A_per_mm2", p->j_design_A_per_m2 * 1e-6);
    vc_app_json_num(o, "j_wire_design_A_per_mm2", a->j_wire_design_A_per_m2 * 1e-6);
    vc_app_json_num(o, "F_design_N", a->Kf_N_per_A * a->i_design_A);
    if (r->have_current) {
        vc_app_json_num(o, "current_A", r->current_A);
        vc_app_json_num(o, "j_bundle_A_per_mm2", r->j_bundle_A_per_m2 * 1e-6);
        vc_app_json_num(o, "j_wire_A_per_mm2", r->j_wire_A_per_m2 * 1e-6);
        vc_app_json_num(o, "force_N", a->Kf_N_per_A * r->current_A);
    }
    return o;
}


void vc_app_model_render_text(FILE *fp, const char *path, const vc_app_model_result *r)
{
    if (r->round) {
        round_text(fp, path, r);
        return;
    }
    const vc_actuator *a = &r->a;
    const vc_actuator_params *p = &r->p;
    double h_b = r->h_b_m, l_b = r->l_b_m;
    fprintf(fp, "analytic actuator for %s (paper 2.5)\n", path);
    fprintf(fp, "  bundle h_b x l_b         %.4g mm x %.4g mm, active length %.4g mm\n", h_b * 1e3,
            l_b * 1e3, p->length_m * 1e3);
    fprintf(fp, "  gap e = l_b + 2 g        %.4g mm\n", a->e_m * 1e3);
    fprintf(fp, "  magnet thickness D       %.4g mm%s\n", a->D_m * 1e3,
            p->magnet_thickness_m > 0 ? "" : " (all the width budget allows)");
    fprintf(fp, "  width margin             %.4g mm of %.4g mm\n", a->width_margin_m * 1e3,
            p->width_m * 1e3);
    if (p->b_formula == VC_B_PAPER)
        fprintf(fp, "  gap field B              %.4g T  (paper eq. 6: Br/(1 + e/D)", a->B_T);
    else
        fprintf(fp, "  gap field B              %.4g T  (circuit: Br/(1 + mu_rec e/(2D))", a->B_T);
    if (p->flux_factor != 1.0)
        fprintf(fp, " x flux factor %.4g", p->flux_factor);
    fprintf(fp, ", ideal iron)\n");
    fprintf(fp, "  turns N                  %.6g%s\n", a->N,
            p->turns > 0 ? " (coil.turns)" : " (from fill factor and wire)");
    fprintf(fp, "  mean turn                %.4g mm, wire %.4g m\n", a->l_turn_m * 1e3,
            a->wire_length_m);
    fprintf(fp, "  resistance R             %.4g ohm at %.4g degC\n", a->R_ohm,
            p->temperature_K - 273.15);
    fprintf(fp, "  mass                     %.4g g copper, %.4g g total\n", a->mass_cu_kg * 1e3,
            a->mass_kg * 1e3);
    fprintf(fp, "  force constant Kf        %.4g N/A (eq. 7: 2 N l B)\n", a->Kf_N_per_A);
    fprintf(fp, "  current for 1 N          %.4g mA\n", a->i_per_N_A * 1e3);
    char label[64];
    snprintf(label, sizeof label, "at j = %.3g A/mm2", p->j_design_A_per_m2 * 1e-6);
    fprintf(fp, "  %-24s i = %.4g A, copper %.4g A/mm2, F = %.4g N\n", label, a->i_design_A,
            a->j_wire_design_A_per_m2 * 1e-6, a->Kf_N_per_A * a->i_design_A);
    fprintf(fp, "  inductance L (estimate)  %.4g mH (ideal-iron window model; FEM gives the real one)\n",
            a->L_H * 1e3);
    fprintf(fp, "  R/Kf^2                   %.4g ohm/(N/A)^2  (E_j = R/Kf^2 * integral F_act^2 dt)\n",
            a->R_over_Kf2);
    if (r->have_current) {
        snprintf(label, sizeof label, "at i = %.4g A", r->current_A);
        fprintf(fp, "  %-24s bundle %.4g A/mm2, copper %.4g A/mm2, F = %.4g N\n", label,
                r->j_bundle_A_per_m2 * 1e-6, r->j_wire_A_per_m2 * 1e-6, a->Kf_N_per_A * r->current_A);
    }
}
