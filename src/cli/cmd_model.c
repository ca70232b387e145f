/* cmd_model.c - `vcoil model DESIGN`: the analytic actuator of paper 2.5. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "cli/cli.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil model DESIGN [--current A] [--set S.K=V]... [--json]\n"
    "The analytic actuator (paper 2.5, eqs. 6-7): gap e, magnet thickness D, width margin,\n"
    "gap field B, turns N, mean turn, R at the coil temperature, copper and total mass,\n"
    "Kf = 2 N l B, current for 1 N, the current at coil.j_design, and an inductance estimate.\n"
    "--current A   also report the current densities and force at this current\n";

typedef struct {
    double current_A;
    int have_current;
    int bad;
} model_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    model_opts *o = user;
    if (strcmp(name, "--current") == 0) {
        vc_error err;
        vc_error_clear(&err);
        if (vc_units_parse(value, VC_DIM_CURRENT, &o->current_A, &err) != VC_OK) {
            fprintf(stderr, "vcoil: error: --current: %s\n", err.msg);
            return 1;
        }
        o->have_current = 1;
    }
    return 0;
}

cJSON *vc_cli_model_json(const vc_design_file *df, const vc_actuator *a,
                         const vc_actuator_params *p)
{
    (void)df;
    cJSON *o = cJSON_CreateObject();
    vc_cli_json_num(o, "e_m", a->e_m);
    vc_cli_json_num(o, "D_m", a->D_m);
    vc_cli_json_num(o, "width_margin_m", a->width_margin_m);
    vc_cli_json_num(o, "B_gap_T", a->B_T);
    cJSON_AddStringToObject(o, "B_formula", vc_b_formula_str(p->b_formula));
    vc_cli_json_num(o, "N_turns", a->N);
    vc_cli_json_num(o, "l_turn_m", a->l_turn_m);
    vc_cli_json_num(o, "wire_length_m", a->wire_length_m);
    vc_cli_json_num(o, "R_ohm", a->R_ohm);
    vc_cli_json_num(o, "T_coil_K", p->temperature_K);
    vc_cli_json_num(o, "mass_cu_kg", a->mass_cu_kg);
    vc_cli_json_num(o, "mass_kg", a->mass_kg);
    vc_cli_json_num(o, "Kf_N_per_A", a->Kf_N_per_A);
    vc_cli_json_num(o, "L_H", a->L_H);
    cJSON_AddStringToObject(o, "L_model", "ideal-iron window: mu0 N^2 l (window + 2 h_b/3) / (e + 2 D/mu_rec)");
    vc_cli_json_num(o, "R_over_Kf2_ohm_per_N2_A2", a->R_over_Kf2);
    vc_cli_json_num(o, "i_per_N_A", a->i_per_N_A);
    vc_cli_json_num(o, "i_design_A", a->i_design_A);
    vc_cli_json_num(o, "j_design_A_per_mm2", p->j_design_A_per_m2 * 1e-6);
    vc_cli_json_num(o, "j_wire_design_A_per_mm2", a->j_wire_design_A_per_m2 * 1e-6);
    vc_cli_json_num(o, "F_design_N", a->Kf_N_per_A * a->i_design_A);
    return o;
}

static void print_human(FILE *fp, const char *path, const vc_actuator *a, const vc_actuator_params *p,
                        double h_b, double l_b)
{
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
}

int vc_cli_model(int argc, char **argv)
{
    static const char *const own[] = {"--current", NULL};
    vc_cli_common c;
    model_opts o = {0};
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
    vc_design_file *df = NULL;
    rc = vc_cli_load_design(c.pos[0], &c, &df);
    if (rc)
        return rc;
    vc_actuator_params p;
    double h_b, l_b;
    vc_actuator_params_from_design(&df->d, &p, &h_b, &l_b);
    vc_actuator a;
    vc_error err;
    vc_error_clear(&err);
    if (vc_actuator_eval(&p, h_b, l_b, &a, NULL, NULL, &err) != VC_OK) {
        snprintf(err.file, sizeof err.file, "%s", c.pos[0]);
        vc_design_free(&df);
        return vc_cli_fail(&err);
    }
    double jb = 0, jw = 0;
    if (o.have_current)
        vc_actuator_current_density(&a, o.current_A, &jb, &jw);
    print_human(c.json ? stderr : stdout, c.pos[0], &a, &p, h_b, l_b);
    if (o.have_current) {
        char label[64];
        snprintf(label, sizeof label, "at i = %.4g A", o.current_A);
        fprintf(c.json ? stderr : stdout, "  %-24s bundle %.4g A/mm2, copper %.4g A/mm2, F = %.4g N\n",
                label, jb * 1e-6, jw * 1e-6, a.Kf_N_per_A * o.current_A);
    }
    if (c.json) {
        cJSON *root = vc_cli_model_json(df, &a, &p);
        if (o.have_current) {
            vc_cli_json_num(root, "current_A", o.current_A);
            vc_cli_json_num(root, "j_bundle_A_per_mm2", jb * 1e-6);
            vc_cli_json_num(root, "j_wire_A_per_mm2", jw * 1e-6);
            vc_cli_json_num(root, "force_N", a.Kf_N_per_A * o.current_A);
        }
        vc_design_free(&df);
        return vc_cli_print_json(root);
    }
    vc_design_free(&df);
    return VC_EXIT_OK;
}
