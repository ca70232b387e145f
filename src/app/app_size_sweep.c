/* app_size_sweep.c - the text and JSON of size --sweep and of the Pareto front of E_j
 * against the coil mass (the engines and their tables and figures: size/size.h,
 * size_sweep.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

enum { SW_NCOL = VC_SIZE_SWEEP_COLS, SW_FEM = VC_SIZE_SWEEP_FEM_COLS };

void vc_app_size_sweep_render_text(FILE *hum, const vc_app_size_opts *o, const vc_sweep *sw,
                                   const vc_size_sweep_result *r)
{
    fprintf(hum, "sizing sweep of %s from %.6g to %.6g%s%s in %d steps (Ipopt%s)\n", sw->key,
            vc_sweep_display(sw, sw->from), vc_sweep_display(sw, sw->to),
            sw->unit[0] ? " " : "", sw->unit, sw->steps, o->optimizer == 2 ? " and NLopt" : "");
    char label[64];
    snprintf(label, sizeof label, "%s %s", sw->name, sw->unit);
    fprintf(hum, "  %10s %10s %10s %10s %12s %10s %8s\n", label, "h_b mm", "l_b mm", "D mm", "E_j J",
            "mass g", "agree");
    for (int i = 0; i < r->n; i++) {
        const double *q = &r->rows[i * SW_NCOL];
        fprintf(hum, "  %10.4g %10.4f %10.4f %10.4f %12.6g %10.4g %8.1e%s\n",
                vc_sweep_display(sw, q[0]), q[1] * 1e3, q[2] * 1e3, q[3] * 1e3, q[4], q[5] * 1e3,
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
                vc_sweep_display(sw, q[0]), f[0] * 1e3, f[1] * 1e3, f[2], f[3], f[4], f[5], f[6],
                f[7] ? "" : "  not converged");
    }
}

cJSON *vc_app_size_sweep_render_json(const vc_sweep *sw, const vc_size_sweep_result *r)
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

void vc_app_pareto_render_text(FILE *hum, const vc_size_pareto_result *pr)
{
    fprintf(hum, "Pareto front E_j / mass (epsilon constraint on the mass, Ipopt)\n");
    fprintf(hum, "  %10s %10s %10s %12s\n", "mass g", "h_b mm", "l_b mm", "E_j J");
    for (int i = 0; i < pr->n; i++) {
        const vc_size_pareto_point *p = &pr->pt[i];
        if (p->ok)
            fprintf(hum, "  %10.4g %10.4f %10.4f %12.6g\n", p->mass_kg * 1e3, p->h_b_m * 1e3,
                    p->l_b_m * 1e3, p->E_j_J);
        else if (p->mass_max_kg >= 0)
            fprintf(hum, "  %10.4g   infeasible (%s)\n", p->mass_max_kg * 1e3, p->status);
    }
}

cJSON *vc_app_pareto_render_json(const vc_size_pareto_result *pr)
{
    cJSON *root = cJSON_CreateObject();
    cJSON *arr = cJSON_AddArrayToObject(root, "pareto");
    for (int i = 0; i < pr->n; i++) {
        const vc_size_pareto_point *p = &pr->pt[i];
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
