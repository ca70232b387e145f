/* app_firmware.c - the firmware loop's parameter header of a design (the controller's
 * Kf, R, L and mass, the Hall calibration of paper eq. 2, filter, rates, limits): the
 * device's controller values (device.h) - the FEM's Kf and L (round: Bl and Le at
 * rest) where control.* is auto, R and the mass from the winding. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "core/fileio.h"

static vc_status firmware_write(const vc_design *d, const char *design,
                                const vc_app_firmware_opts *o, vc_app_firmware_result *r,
                                vc_error *err)
{
    r->out = o->out;
    vc_ctl_opts co = o->co;
    vc_tran_params pl;
    vc_status st = VC_OK;
    double *ky = NULL, *kk = NULL;
    /* the design's measured Kf(x) (plant.kfx, written by fit kfx --update) unless the
     * caller gave a table; relative to the design's folder (docs/fit.md) */
    if (co.kfx_n == 0 && d->plant.kfx[0]) {
        st = vc_ctl_design_kfx(d, r->kfx_from, sizeof r->kfx_from, &co.kfx_n, &ky, &kk, err);
        if (st != VC_OK && err->file[0] == '\0')
            snprintf(err->file, sizeof err->file, "%s", design);
        co.kfx_y_m = ky;
        co.kfx_N_per_A = kk;
    }
    r->hall_fitted = d->sensors.hall_k_m_per_V2 > 0;
    /* the device's controller values (device.h): the FEM's Kf and L where [control]
     * leaves them auto, the same numbers the transient check simulates */
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.design_path = o->design_file;
    vc_device *own = NULL;
    if (st == VC_OK && !o->device)
        st = vc_device_new(d, &dop, &own, err);
    const vc_device *dev = o->device ? o->device : own;
    if (st == VC_OK)
        st = vc_ctl_from_device(dev, &co, &r->fw, &pl, err);
    if (st == VC_OK)
        r->ctl = *vc_device_control(dev);
    vc_device_free(&own);
    free(ky);
    free(kk);
    if (st != VC_OK)
        return st;
    vc_afile f;
    const char *inputs[1] = {design};
    if ((st = vc_afile_open(&f, o->out, inputs, 1, err)) != VC_OK)
        return st;
    if (vc_ctl_header_write(f.fp, &r->fw, &pl, design) != VC_OK) {
        vc_afile_abort(&f);
        return vc_error_set(err, VC_ERR_IO, o->out, 0, "cannot write the header");
    }
    return vc_afile_commit(&f, err);
}

vc_status vc_app_firmware(const vc_design *d, const char *design, const vc_app_firmware_opts *o,
                          vc_app_firmware_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    return firmware_write(d, design, o, r, err);
}

void vc_app_firmware_render_text(FILE *hp, const char *design, const vc_app_firmware_opts *o,
                                 const vc_app_firmware_result *r)
{
    const vc_fw_params *fw = &r->fw;
    fprintf(hp, "firmware parameters of %s -> %s\n", design, r->out);
    fprintf(hp, "  Kf %.6g N/A, R %.6g ohm, L %.6g mH, m %.4g g; supply %.4g V, i max %.4g A\n",
            fw->kf_N_per_A, fw->r_ohm, fw->l_H * 1e3, fw->mass_kg * 1e3, fw->supply_V,
            fw->current_max_A);
    const vc_device_value *v[3] = {&r->ctl.kf_N_per_A, &r->ctl.l_H, &r->ctl.r_ohm};
    static const char *const W[3] = {"Kf", "L", "R"};
    for (int k = 0; k < 3; k++) /* where each value comes from (device.h) */
        fprintf(hp, "  %-2s from %s: %s\n", W[k], vc_device_source_str(v[k]->source), v[k]->note);
    fprintf(hp, "  sensors every %.4g us, update every %.4g us; %s filter over %d samples\n",
            fw->sample_period_s * 1e6, fw->update_period_s * 1e6,
            fw->filter == VC_FW_FILTER_KALMAN ? "Kalman" : "regression", fw->window);
    if (fw->kfx_n > 0)
        fprintf(hp, "  Kf(x) compensation: %d points from y = %.4g mm every %.4g mm (from %s)\n",
                fw->kfx_n, fw->kfx_y0_m * 1e3, fw->kfx_dy_m * 1e3,
                r->kfx_from[0] ? r->kfx_from : o->kfx_source ? o->kfx_source : "--kfx");
    if (r->hall_fitted)
        fprintf(hp, "  Hall map from [sensors] (measured): k %.6g 1/V, x0 %.4g mm\n",
                fw->hall_k_per_V, fw->hall_x0_m * 1e3);
}

cJSON *vc_app_firmware_render_json(const vc_app_firmware_result *r)
{
    const vc_fw_params *fw = &r->fw;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "header", r->out);
    vc_app_json_num(j, "Kf_N_per_A", fw->kf_N_per_A);
    vc_app_json_num(j, "R_ohm", fw->r_ohm);
    vc_app_json_num(j, "L_H", fw->l_H);
    vc_app_json_num(j, "mass_kg", fw->mass_kg);
    vc_app_json_num(j, "sample_period_s", fw->sample_period_s);
    vc_app_json_num(j, "update_period_s", fw->update_period_s);
    cJSON_AddNumberToObject(j, "filter_window", fw->window);
    return j;
}

/* Lines starting with '#' are the file's own comments; at most 40 lines are shown, each
 * cut at 300 characters, so a stray file cannot flood the output. */
vc_status vc_app_firmware_render_target(FILE *hp, const char *figures, vc_error *err)
{
    /* the one text reader: a regular file (a FIFO would block), size cap, UTF-8, no NUL;
     * a file it refuses is shown as nothing, as a missing one */
    char *text = NULL;
    vc_error e;
    vc_error_clear(&e);
    vc_status st = figures ? vc_file_read_text(figures, "target-figures file", &text, NULL, &e)
                           : VC_ERR_INPUT;
    if (st == VC_ERR_NOMEM)
        return vc_error_set(err, VC_ERR_NOMEM, figures, 0, "out of memory reading the target figures");
    if (st != VC_OK)
        return VC_OK;
    int shown = 0;
    for (char *p = text, *nl; p && *p && shown < 40; p = nl ? nl + 1 : NULL) {
        nl = strchr(p, '\n');
        size_t n = nl ? (size_t)(nl - p) : strlen(p);
        if (p[0] != '#') {
            fprintf(hp, "%.*s\n", (int)(n < 299 ? n : 299), p);
            shown++;
        }
    }
    free(text);
    return VC_OK;
}
