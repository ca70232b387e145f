/* app_demag.c - the magnets against irreversible demagnetisation (docs/fem.md,
 * "Magnets"): the worst reverse field of a coupled solve at each profile's peak
 * current, both signs, with the coil at rest, against the knee HcJ at the hottest
 * magnet temperature (Furlani, "Permanent Magnet and Electromechanical Devices",
 * 2001, 2.4: a sintered NdFeB magnet recovers along its recoil line as long as the
 * field along its magnetisation stays above -HcJ; HcJ falls by about 0.6 %/K). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "app/app.h"

vc_status vc_app_demag_check(const vc_design *d, int n, const double *i_peak_A,
                             const char *const *names, vc_app_demag *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    r->pass = 1;
    r->magnet_T_K = d->magnet.temperature_K;
    r->hcj_A_per_m = vc_design_magnet_hcj(d);
    r->br_T = vc_design_magnet_br(d);
    if (!(d->magnet.hcj_A_per_m > 0.0)) {
        r->skipped = 1;
        snprintf(r->reason, sizeof r->reason,
                 "magnet.hcj is none (give magnet.grade or magnet.hcj for the check)");
        return VC_OK;
    }
    r->n = n < VC_APP_DEMAG_MAX ? n : VC_APP_DEMAG_MAX;
    /* the kind's coupled solve at rest (device.h); the device needs no FEM of its own */
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.fem = 0;
    vc_device *dev = NULL;
    vc_status st = vc_device_new(d, &dop, &dev, err);
    for (int k = 0; k < r->n && st == VC_OK; k++) {
        r->row[k].H_reverse_A_per_m = r->row[k].H_element_A_per_m = -INFINITY;
        snprintf(r->row[k].name, sizeof r->row[k].name, "%s", names[k]);
        r->row[k].i_A = fabs(i_peak_A[k]);
        for (int s = -1; s <= 1; s += 2) {
            vc_device_magnets mg;
            if ((st = vc_device_magnet_reverse(dev, s * r->row[k].i_A, &mg, err)) != VC_OK) {
                vc_error_prefix(err, "demagnetisation check, %s at %+.4g A: ", names[k],
                                s * r->row[k].i_A);
                break;
            }
            r->row[k].H_element_A_per_m = fmax(r->row[k].H_element_A_per_m, mg.H_reverse_A_per_m);
            if (mg.H_far_reverse_A_per_m > r->row[k].H_reverse_A_per_m) {
                r->row[k].H_reverse_A_per_m = mg.H_far_reverse_A_per_m;
                r->row[k].xy_m[0] = mg.xy_m[0];
                r->row[k].xy_m[1] = mg.xy_m[1];
            }
        }
        r->row[k].margin = 1.0 - r->row[k].H_reverse_A_per_m / r->hcj_A_per_m;
        if (r->row[k].margin < r->row[r->worst].margin)
            r->worst = k;
        if (!(r->row[k].margin >= 0.0))
            r->pass = 0;
    }
    vc_device_free(&dev);
    return st;
}

void vc_app_demag_render_text(FILE *fp, const vc_app_demag *r)
{
    if (r->skipped) {
        fprintf(fp, "  demagnetisation check skipped: %s\n", r->reason);
        return;
    }
    fprintf(fp, "  demagnetisation check at %.1f degC (Br %.4g T, knee HcJ %.1f kA/m), coil at rest, "
                "-+ each profile's peak current:\n",
            r->magnet_T_K - 273.15, r->br_T, r->hcj_A_per_m * 1e-3);
    for (int k = 0; k < r->n; k++)
        fprintf(fp, "    %-16s i %7.4g A: worst reverse field %7.1f kA/m at (%.2f, %.2f) mm "
                    "(element peak %.1f kA/m), margin %+.1f %% %s\n",
                r->row[k].name, r->row[k].i_A, r->row[k].H_reverse_A_per_m * 1e-3,
                r->row[k].xy_m[0] * 1e3, r->row[k].xy_m[1] * 1e3,
                r->row[k].H_element_A_per_m * 1e-3, 100 * r->row[k].margin,
                r->row[k].margin >= 0 ? "pass" : "FAIL (the magnet would demagnetise)");
}

cJSON *vc_app_demag_render_json(const vc_app_demag *r)
{
    cJSON *j = cJSON_CreateObject();
    if (r->skipped) {
        cJSON_AddStringToObject(j, "skipped", r->reason);
        return j;
    }
    vc_app_json_num(j, "magnet_temperature_K", r->magnet_T_K);
    vc_app_json_num(j, "HcJ_A_per_m", r->hcj_A_per_m);
    vc_app_json_num(j, "Br_T", r->br_T);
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
        vc_app_json_num(p, "margin", r->row[k].margin);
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
