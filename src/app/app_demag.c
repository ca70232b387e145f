/* app_demag.c - the text and JSON of the magnets' demagnetisation check (the device's,
 * vc_device_demag_check; docs/fem.md, "Magnets") and `vcoil run`'s stage around it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

void vc_app_demag_render_text(FILE *fp, const vc_device_demag *r)
{
    if (r->skipped) {
        fprintf(fp, "  demagnetisation check skipped: %s\n", r->reason);
        return;
    }
    char where[96] = "coil at rest";
    if (r->n_pos > 1)
        snprintf(where, sizeof where, "coil at %d positions over %+.3g .. %+.3g mm", r->n_pos,
                 r->pos_lo_m * 1e3, r->pos_hi_m * 1e3);
    fprintf(fp, "  demagnetisation check at %.1f degC (Br %.4g T, knee HcJ %.1f kA/m), %s, "
                "-+ each profile's peak current:\n",
            r->magnet_T_K - 273.15, r->br_T, r->hcj_A_per_m * 1e-3, where);
    if (r->coupling > 0)
        fprintf(fp, "    the magnets at magnet.temperature %.1f degC + thermal.magnet_coupling %.3g x "
                    "the coil's worst steady rise %.3g K\n",
                r->magnet_T_given_K - 273.15, r->coupling, r->coil_rise_K);
    for (int k = 0; k < r->n; k++) {
        char at[48] = "";
        if (r->n_pos > 1)
            snprintf(at, sizeof at, ", coil at %+.3g mm", r->row[k].x_m * 1e3);
        fprintf(fp, "    %-16s i %7.4g A: worst reverse field %7.1f kA/m at (%.2f, %.2f) mm%s "
                    "(element peak %.1f kA/m), margin %+.1f %% %s; Kf %.4g N/A at i_peak\n",
                r->row[k].name, r->row[k].i_A, r->row[k].H_reverse_A_per_m * 1e-3,
                r->row[k].xy_m[0] * 1e3, r->row[k].xy_m[1] * 1e3, at,
                r->row[k].H_element_A_per_m * 1e-3, 100 * r->row[k].margin,
                r->row[k].margin >= 0 ? "pass" : "FAIL (the magnet would demagnetise)",
                r->row[k].kf_N_per_A);
    }
}

cJSON *vc_app_demag_render_json(const vc_device_demag *r)
{
    cJSON *j = cJSON_CreateObject();
    if (r->skipped) {
        cJSON_AddStringToObject(j, "skipped", r->reason);
        return j;
    }
    vc_app_json_num(j, "magnet_temperature_K", r->magnet_T_K);
    vc_app_json_num(j, "HcJ_A_per_m", r->hcj_A_per_m);
    vc_app_json_num(j, "Br_T", r->br_T);
    if (r->coupling > 0) { /* thermal.magnet_coupling: the coil's heat in the magnets */
        vc_app_json_num(j, "magnet_coupling", r->coupling);
        vc_app_json_num(j, "coil_rise_K", r->coil_rise_K);
    }
    if (r->n_pos > 1) {
        vc_app_json_num(j, "position_lo_m", r->pos_lo_m);
        vc_app_json_num(j, "position_hi_m", r->pos_hi_m);
        cJSON_AddNumberToObject(j, "positions", r->n_pos);
    }
    cJSON_AddBoolToObject(j, "pass", r->pass);
    vc_app_json_num(j, "margin", r->n ? r->row[r->worst].margin : (double)NAN);
    cJSON *a = cJSON_AddArrayToObject(j, "profiles");
    for (int k = 0; k < r->n; k++) {
        cJSON *p = cJSON_CreateObject();
        cJSON_AddStringToObject(p, "profile", r->row[k].name);
        vc_app_json_num(p, "i_peak_A", r->row[k].i_A);
        vc_app_json_num(p, "H_reverse_A_per_m", r->row[k].H_reverse_A_per_m);
        vc_app_json_num(p, "H_element_A_per_m", r->row[k].H_element_A_per_m);
        cJSON *xy = cJSON_AddArrayToObject(p, "xy_m");
        cJSON_AddItemToArray(xy, cJSON_CreateNumber(r->row[k].xy_m[0]));
        cJSON_AddItemToArray(xy, cJSON_CreateNumber(r->row[k].xy_m[1]));
        if (r->n_pos > 1) /* along the stroke: the worst position (at rest: 0, unsaid) */
            vc_app_json_num(p, "position_m", r->row[k].x_m);
        vc_app_json_num(p, "margin", r->row[k].margin);
        vc_app_json_num(p, "Kf_N_per_A", r->row[k].kf_N_per_A);
        cJSON_AddItemToArray(a, p);
    }
    return j;
}

void vc_app_demag_line(FILE *fp, const vc_app_demag_fields *m)
{
    if (!isfinite(m->H_A_per_m))
        return;
    fprintf(fp, "  magnets                  worst reverse field %.1f kA/m at (%.2f, %.2f) mm away from "
                "corners (element peak %.1f kA/m at (%.2f, %.2f) mm)\n",
            m->H_far_A_per_m * 1e-3, m->far_xy_m[0] * 1e3, m->far_xy_m[1] * 1e3,
            m->H_A_per_m * 1e-3, m->xy_m[0] * 1e3, m->xy_m[1] * 1e3);
    if (m->hcj_A_per_m > 0)
        fprintf(fp, "                           knee HcJ %.1f kA/m at %.1f degC: margin %+.1f %%%s\n",
                m->hcj_A_per_m * 1e-3, m->T_K - 273.15, 100 * (1 - m->H_far_A_per_m / m->hcj_A_per_m),
                m->H_far_A_per_m > m->hcj_A_per_m ? " (would demagnetise)" : "");
    else
        fprintf(fp, "                           magnet.hcj none: no knee to compare\n");
}

static void add_xy(cJSON *j, const char *key, const double xy[2])
{
    cJSON *a = cJSON_AddArrayToObject(j, key);
    cJSON_AddItemToArray(a, cJSON_CreateNumber(xy[0]));
    cJSON_AddItemToArray(a, cJSON_CreateNumber(xy[1]));
}

void vc_app_demag_json(cJSON *j, const vc_app_demag_fields *m)
{
    vc_app_json_num(j, "H_magnet_reverse_A_per_m", m->H_far_A_per_m);
    add_xy(j, "H_magnet_reverse_xy_m", m->far_xy_m);
    vc_app_json_num(j, "H_magnet_element_reverse_A_per_m", m->H_A_per_m);
    add_xy(j, "H_magnet_element_reverse_xy_m", m->xy_m);
    vc_app_json_num(j, "magnet_temperature_K", m->T_K);
    double hcj = m->hcj_A_per_m;
    vc_app_json_num(j, "HcJ_A_per_m", hcj > 0 ? hcj : (double)NAN);
    vc_app_json_num(j, "demag_margin", hcj > 0 ? 1 - m->H_far_A_per_m / hcj : (double)NAN);
}

/* `vcoil run`'s demagnetisation stage (app_run.h). */
vc_status vc_app_run_demag(const vc_design *d, const vc_app_run_opts *o, vc_app_run_result *r,
                           vc_error *err)
{
    double ip[VC_DEVICE_DEMAG_MAX];
    const char *nm[VC_DEVICE_DEMAG_MAX];
    int n = 0;
    double rise = 0.0; /* the coil's worst steady rise over the profiles (P R_th) */
    for (int k = 0; k < r->n_profiles && n < VC_DEVICE_DEMAG_MAX; k++)
        if (r->prof[k].have_tran) {
            ip[n] = r->prof[k].tran.r->i_peak_A;
            nm[n++] = r->prof[k].tran_name;
            rise = fmax(rise, r->prof[k].tran.r->T_rise_steady_K);
        }
    /* the magnets at the coil's heat (thermal.magnet_coupling), their Br and HcJ there */
    vc_design dh = *d;
    dh.magnet.temperature_K = vc_design_magnet_temperature(d, rise);
    /* along the profiles' travel: its ends and the rest position (else the middle), as
     * the device takes positions: x from rest, + as the key goes down (travel_m is the
     * plant's y = -x) */
    double lo = -r->travel_m[1] + 0.0, hi = -r->travel_m[0] + 0.0;
    double pos[3] = {lo, lo <= 0.0 && 0.0 <= hi ? 0.0 : 0.5 * (lo + hi), hi};
    int np = hi > lo ? 3 : 1;
    if (np == 3 && (pos[1] == lo || pos[1] == hi)) { /* rest at an end: the middle too */
        pos[1] = 0.5 * (lo + hi);
    }
    vc_status st = vc_device_demag_check_stroke(&dh, n, ip, nm, np, pos, &r->demag, err);
    r->have_demag = st == VC_OK;
    if (st == VC_OK && d->thermal.magnet_coupling > 0) {
        r->demag.magnet_T_given_K = d->magnet.temperature_K;
        r->demag.coupling = d->thermal.magnet_coupling;
        r->demag.coil_rise_K = rise;
    }
    if (st == VC_OK && o->text)
        vc_app_demag_render_text(o->text, &r->demag);
    if (st != VC_OK || r->demag.pass)
        return st;
    const vc_device_demag_row *w = &r->demag.row[r->demag.worst];
    char line[400];
    snprintf(line, sizeof line, "demagnetisation: %s at %.4g A, the coil at %+.3g mm, reverse "
             "field %.1f kA/m at (%.2f, %.2f) mm against HcJ %.1f kA/m at %.0f degC (margin "
             "%+.1f %%): a higher-HcJ grade (H, SH), a cooler magnet or less current", w->name,
             w->i_A, w->x_m * 1e3, w->H_reverse_A_per_m * 1e-3, w->xy_m[0] * 1e3,
             w->xy_m[1] * 1e3, r->demag.hcj_A_per_m * 1e-3, r->demag.magnet_T_K - 273.15,
             100 * w->margin);
    size_t len = strlen(r->advice);
    snprintf(r->advice + len, sizeof r->advice - len, "%s%s", len ? "; " : "", line);
    r->checks_failed = 1;
    return VC_OK;
}
