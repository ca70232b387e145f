/* app_firmware.c - the firmware loop's parameter header of a design (the controller's
 * Kf, R, L and mass, the Hall calibration of paper eq. 2, filter, rates, limits). A
 * round design (docs/round.md, "Firmware") takes Kf and L from plant.kf / plant.l when
 * given, else from one round FEM solve at rest (Bl and Le at the design current), and R
 * and the mass from the winding; control.* keys still outrank them. */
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
        st = vc_app_design_kfx(d, r->kfx_from, sizeof r->kfx_from, &co.kfx_n, &ky, &kk, err);
        if (st != VC_OK && err->file[0] == '\0')
            snprintf(err->file, sizeof err->file, "%s", design);
        co.kfx_y_m = ky;
        co.kfx_N_per_A = kk;
    }
    r->hall_fitted = d->sensors.hall_k_m_per_V2 > 0;
    if (st == VC_OK)
        st = vc_ctl_from_design(d, &co, &r->fw, &pl, err);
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

/* The round plant: the design with plant.kf / plant.l filled from the FEM at rest
 * where it leaves them auto, then the planar path (control.c's round branch takes R
 * and the mass from the winding). */
static vc_status round_firmware(const vc_design *d, const char *design,
                                const vc_app_firmware_opts *o, vc_app_firmware_result *r,
                                vc_error *err)
{
    vc_design *dr = malloc(sizeof *dr);
    if (!dr)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    *dr = *d;
    vc_status st = VC_OK;
    if (!(d->plant.kf_N_per_A > 0 && d->plant.l_H > 0)) {
        vc_fem_round_out fo;
        st = vc_fem_round_solve(d, 0.0, 1, 0.0, &fo, err);
        if (st == VC_OK) {
            if (!(dr->plant.kf_N_per_A > 0))
                dr->plant.kf_N_per_A = fo.Kf_N_per_A;
            if (!(dr->plant.l_H > 0))
                dr->plant.l_H = fo.L_incremental_H; /* dpsi/di (docs/round.md) */
        }
    }
    if (st == VC_OK) {
        st = firmware_write(dr, design, o, r, err);
        r->round_fem = !(d->plant.kf_N_per_A > 0 && d->plant.l_H > 0);
    }
    free(dr);
    return st;
}

vc_status vc_app_firmware(const vc_design *d, const char *design, const vc_app_firmware_opts *o,
                          vc_app_firmware_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    if (d->actuator.kind == VC_KIND_ROUND)
        return round_firmware(d, design, o, r, err);
    if (vc_app_require_flat(d, "firmware", err) != VC_OK)
        return err->status;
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
    if (r->round_fem)
        fprintf(hp, "  round design: Kf and L where plant.kf / plant.l are auto from the round FEM "
                    "at rest (Bl, Le); R and m from the winding\n");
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
void vc_app_firmware_render_target(FILE *hp, const char *figures)
{
    FILE *fp = figures ? fopen(figures, "r") : NULL;
    if (!fp)
        return;
    char line[300];
    int shown = 0, at_start = 1;
    while (shown < 40 && fgets(line, sizeof line, fp)) {
        size_t n = strlen(line);
        int whole = n > 0 && line[n - 1] == '\n';
        if (at_start && line[0] != '#') {
            fputs(line, hp);
            if (!whole)
                fputc('\n', hp);
            shown++;
        }
        at_start = whole;
    }
    fclose(fp);
}
