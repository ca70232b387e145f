/* app_fem_sweep.c - the text and JSON of `vcoil fem --sweep KEY=FROM:TO:N` (the engine,
 * its table and figure: size/size.h, size_fem_sweep.c; docs/fem.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

enum { SW_KEY, SW_BMEAN, SW_BCENTER, SW_WALL, SW_FAR, SW_PEAK, SW_KF, SW_L, SW_NEWTON, SW_TRI, SW_MASS,
       SW_NCOL };
_Static_assert((int)SW_NCOL == (int)VC_SIZE_FEM_SWEEP_COLS, "fem sweep columns");

void vc_app_fem_sweep_render_text(FILE *hum, const char *design, const vc_app_fem_sweep_opts *o,
                                  const vc_size_fem_sweep_result *r)
{
    const vc_sweep *sw = o->sw;
    fprintf(hum, "FEM sweep of %s over %s from %.6g to %.6g%s%s in %d steps\n", design, sw->key,
            vc_sweep_display(sw, sw->from), vc_sweep_display(sw, sw->to),
            sw->unit[0] ? " " : "", sw->unit, sw->steps);
    char label[64];
    snprintf(label, sizeof label, "%s %s", sw->name, sw->unit);
    fprintf(hum, "  %14s %9s %9s %9s %9s %9s %9s %8s %6s %8s %8s\n", label, "Bgap_T", "Bctr_T",
            "wall_T", "far_T", "elem_T", "Kf_N/A", "L_mH", "Newton", "tri", "iron_g");
    for (int i = 0; i < r->n; i++) {
        const double *q = &r->rows[i * SW_NCOL];
        fprintf(hum, "  %14.6g %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f %8.4f %6d %8d %8.1f\n",
                vc_sweep_display(sw, q[SW_KEY]), q[SW_BMEAN], q[SW_BCENTER], q[SW_WALL], q[SW_FAR],
                q[SW_PEAK], q[SW_KF], q[SW_L] * 1e3, (int)q[SW_NEWTON], (int)q[SW_TRI],
                q[SW_MASS] * 1e3);
    }
    fprintf(hum, "  iron_g: the two walls' mass per key (iron.density)\n");
    if (!r->have_ideal)
        return;
    fprintf(hum, "  against ideal iron (Bgap %.4f T, solved at the design's %.4g mm wall): ratio",
            r->B_ideal_T, r->t_ideal_m * 1e3);
    for (int i = 0; i < r->n; i++)
        fprintf(hum, " %.4f", r->rows[i * SW_NCOL + SW_BMEAN] / r->B_ideal_T);
    fprintf(hum, "\n  wall for 90 / 95 / 98 %% of it (Brent on the FEM's ratio, bracketed by the sweep):\n");
    for (int q = 0; q < 3; q++) {
        if (isfinite(r->t_ratio_m[q]))
            fprintf(hum, "    %2.0f %%  %.3f mm, iron %.1f g per key (%d solves; %s)\n",
                    100 * r->ratio_target[q], r->t_ratio_m[q] * 1e3, r->mass_ratio_kg[q] * 1e3,
                    r->ratio_solves[q], r->ratio_ending[q]);
        else
            fprintf(hum, "    %2.0f %%  none: %s\n", 100 * r->ratio_target[q], r->ratio_ending[q]);
    }
}

cJSON *vc_app_fem_sweep_render_json(const vc_app_fem_sweep_opts *o, const vc_size_fem_sweep_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "sweep", o->sw->key);
    cJSON *arr = cJSON_AddArrayToObject(root, "points");
    static const char *const keys[SW_NCOL] = {"value_si", "B_gap_mean_T", "B_gap_center_T",
                                              "B_wall_mid_T", "B_iron_far_max_T", "B_iron_max_T",
                                              "Kf_N_per_A", "L_H", "newton_iterations", "triangles",
                                              "iron_mass_kg"};
    for (int i = 0; i < r->n; i++) {
        cJSON *j = cJSON_CreateObject();
        for (int k = 0; k < SW_NCOL; k++)
            vc_app_json_num(j, keys[k], r->rows[i * SW_NCOL + k]);
        if (r->have_ideal)
            vc_app_json_num(j, "ratio_to_ideal", r->rows[i * SW_NCOL + SW_BMEAN] / r->B_ideal_T);
        cJSON_AddItemToArray(arr, j);
    }
    if (r->have_ideal) { /* new keys only */
        vc_app_json_num(root, "B_gap_mean_ideal_T", r->B_ideal_T);
        vc_app_json_num(root, "thickness_90_m", r->t_ratio_m[0]);
        vc_app_json_num(root, "thickness_95_m", r->t_ratio_m[1]);
        vc_app_json_num(root, "thickness_98_m", r->t_ratio_m[2]);
        vc_app_json_num(root, "ideal_wall_m", r->t_ideal_m);
        vc_app_json_num(root, "root_xtol_m", VC_SIZE_IRON_XTOL_M);
        cJSON *ts = cJSON_AddArrayToObject(root, "thickness_targets");
        for (int q = 0; q < 3; q++) {
            cJSON *t = cJSON_CreateObject();
            vc_app_json_num(t, "ratio", r->ratio_target[q]);
            vc_app_json_num(t, "thickness_m", r->t_ratio_m[q]);
            vc_app_json_num(t, "iron_mass_kg", r->mass_ratio_kg[q]);
            cJSON_AddNumberToObject(t, "solves", r->ratio_solves[q]);
            cJSON_AddStringToObject(t, "ending", r->ratio_ending[q]);
            cJSON_AddItemToArray(ts, t);
        }
    }
    return root;
}
