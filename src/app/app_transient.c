/* app_transient.c - the coil, drive and firmware loop of a design against a profile
 * (paper 2.6 and 3.2): the checks of [limits], Figs. 12-14, the loop's computation
 * time, and sweeps of a design key varied in memory. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

/* A value's provenance word (device.h), "plant.l"-style for a given one. */
static const char *src_word(const vc_device_value *v)
{
    return vc_device_source_str(v->source);
}

static cJSON *result_json(const vc_tran_result *r, const vc_fw_params *fw, const vc_tran_params *pl,
                          const vc_tran_timing *tm, const char *l_source, const vc_device_plant *ps,
                          const vc_device_plant *cs)
{
    cJSON *j = cJSON_CreateObject();
    vc_app_json_num(j, "V_peak_V", r->V_peak_V);
    vc_app_json_num(j, "i_peak_A", r->i_peak_A);
    vc_app_json_num(j, "j_peak_A_per_mm2", r->j_peak_A_per_m2 * 1e-6);
    vc_app_json_num(j, "j_rms_A_per_mm2", r->j_rms_A_per_m2 * 1e-6);
    vc_app_json_num(j, "P_j_mean_W", r->P_j_mean_W);
    vc_app_json_num(j, "T_rise_K", r->T_rise_K);
    vc_app_json_num(j, "force_rms_error_N", r->force_rms_error_N);
    vc_app_json_num(j, "force_peak_error_N", r->force_peak_error_N);
    cJSON_AddBoolToObject(j, "pass", r->pass);
    cJSON *f = cJSON_AddArrayToObject(j, "failed_checks");
    for (int k = 0; k < r->n_failed; k++)
        cJSON_AddItemToArray(f, cJSON_CreateString(r->failed[k]));
    vc_app_json_num(j, "V_applied_peak_V", r->V_applied_peak_V);
    vc_app_json_num(j, "E_j_J", r->E_j_J);
    vc_app_json_num(j, "T_rise_steady_K", r->T_rise_steady_K);
    vc_app_json_num(j, "t_force_peak_error_s", r->t_force_peak_error_s);
    vc_app_json_num(j, "latency_s", r->latency_s);
    vc_app_json_num(j, "duration_s", r->duration_s);
    cJSON_AddNumberToObject(j, "updates", r->n_updates);
    cJSON_AddNumberToObject(j, "saturated_updates", r->n_saturated);
    cJSON_AddNumberToObject(j, "samples", r->n_samples);
    cJSON_AddNumberToObject(j, "adc_clipped_samples", r->n_adc_clipped);
    vc_app_json_num(j, "energy_in_J", r->E_in_J);
    vc_app_json_num(j, "energy_mech_J", r->E_mech_J);
    vc_app_json_num(j, "energy_mag_change_J", r->dE_mag_J);
    vc_app_json_num(j, "energy_residual_J", r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J);
    if (tm) {
        vc_app_json_num(j, "update_time_worst_s", tm->worst_s);
        vc_app_json_num(j, "update_time_worst_raw_s", tm->worst_raw_s);
        vc_app_json_num(j, "update_time_mean_s", tm->mean_s);
        vc_app_json_num(j, "sample_time_mean_s", tm->sample_mean_s);
    }
    cJSON *c = cJSON_AddObjectToObject(j, "controller");
    vc_app_json_num(c, "R_ohm", fw->r_ohm);
    vc_app_json_num(c, "Kf_N_per_A", fw->kf_N_per_A);
    vc_app_json_num(c, "L_H", fw->l_H);
    vc_app_json_num(c, "mass_kg", fw->mass_kg);
    cJSON_AddStringToObject(c, "Kf_source", src_word(&cs->kf_N_per_A));
    cJSON_AddStringToObject(c, "L_source", src_word(&cs->l_H));
    cJSON *p = cJSON_AddObjectToObject(j, "plant");
    vc_app_json_num(p, "R_ohm", pl->r_ref_ohm);
    vc_app_json_num(p, "R_ref_T_K", pl->t_ref_K);
    vc_app_json_num(p, "Kf_N_per_A", pl->kf_N_per_A);
    vc_app_json_num(p, "L_H", pl->l_H);
    cJSON_AddStringToObject(p, "L_source", l_source ? l_source : "plant.l");
    cJSON_AddStringToObject(p, "Kf_source", src_word(&ps->kf_N_per_A));
    vc_app_json_num(p, "mass_kg", pl->mass_kg);
    vc_app_json_num(p, "N_turns", pl->turns);
    return j;
}

/* The text after the plant's L saying where it came from. */
static const char *l_note(const char *l_source)
{
    if (l_source && strcmp(l_source, "fem") == 0)
        return " (FEM, incremental with the end turns)";
    if (l_source && strcmp(l_source, "analytic") == 0)
        return " (analytic estimate)";
    return "";
}

static void print_human(FILE *fp, const char *design, const char *profile, const vc_tran_result *r,
                        const vc_fw_params *fw, const vc_tran_params *pl, const vc_ctl_opts *co,
                        const vc_tran_limits *lim, const vc_tran_timing *tm, const char *kfx_from,
                        const char *l_source)
{
    fprintf(fp, "transient check of %s with %s (paper 2.6, 3.2)\n", design, profile);
    fprintf(fp, "  plant       R %.4g ohm at %.4g degC, Kf %.4g N/A, L %.4g mH%s, m %.4g g, N %.0f\n",
            pl->r_ref_ohm, pl->t_ref_K - 273.15, pl->kf_N_per_A, pl->l_H * 1e3,
            l_note(l_source), pl->mass_kg * 1e3, pl->turns);
    if (pl->kfx_n >= 2) {
        double kmin = INFINITY, kmax = 0;
        for (int j = 0; j < pl->kfx_n; j++) {
            kmin = fmin(kmin, pl->kfx_N_per_A[j]);
            kmax = fmax(kmax, pl->kfx_N_per_A[j]);
        }
        fprintf(fp, "              Kf(x) from the table%s%s instead: %.4g..%.4g N/A over y = %.4g..%.4g mm "
                    "(%d points)\n", kfx_from[0] ? " plant.kfx = " : "", kfx_from,
                kmin, kmax, pl->kfx_y_m[0] * 1e3, pl->kfx_y_m[pl->kfx_n - 1] * 1e3, pl->kfx_n);
    }
    fprintf(fp, "  controller  R %.4g ohm, Kf %.4g N/A, L %.4g mH, m %.4g g; %s filter, %s law\n",
            fw->r_ohm, fw->kf_N_per_A, fw->l_H * 1e3, fw->mass_kg * 1e3,
            co->filter == VC_FW_FILTER_KALMAN ? "Kalman" : (co->lr_degree == 1 ? "line regression" : "parabola regression"),
            co->law == VC_FW_LAW_ZOH ? "ZOH-exact eq. 9" : "eq. 9 (backward difference)");
    if (fw->kfx_n >= 2)
        fprintf(fp, "              Kf(x) compensated on the firmware's grid: %d points from y = %.4g mm every %.4g mm\n",
                fw->kfx_n, fw->kfx_y0_m * 1e3, fw->kfx_dy_m * 1e3);
    fprintf(fp, "  loop        %.4g kHz update, %.4g us delay, %.4g kHz sensors (%d bits, %.3g um noise), %.4g kHz %s PWM\n",
            pl->update_rate_Hz * 1e-3, pl->delay_s * 1e6, pl->sample_rate_Hz * 1e-3, pl->adc_bits,
            pl->noise_m * 1e6, pl->pwm_frequency_Hz * 1e-3, vc_tran_pwm_str(pl->pwm));
    fprintf(fp, "  duration    %.4g s, %d updates (%d saturated), %d samples\n", r->duration_s,
            r->n_updates, r->n_saturated, r->n_samples);
    fprintf(fp, "  V peak      %.4g V demanded (limit %.4g V), %.4g V applied\n", r->V_peak_V,
            lim->voltage_peak_V, r->V_applied_peak_V);
    fprintf(fp, "  i peak      %.4g A (limit %.4g A)\n", r->i_peak_A, lim->current_peak_A);
    fprintf(fp, "  j peak/RMS  %.4g / %.4g A/mm2 (bundle N i / (h_b l_b); paper Fig. 14: RMS < 2)\n",
            r->j_peak_A_per_m2 * 1e-6, r->j_rms_A_per_m2 * 1e-6);
    fprintf(fp, "  Joule       %.4g J, mean %.4g W\n", r->E_j_J, r->P_j_mean_W);
    fprintf(fp, "  T rise      %.3g K over the profile, %.3g K if repeated for ever (P R_th)\n",
            r->T_rise_K, r->T_rise_steady_K);
    fprintf(fp, "  force error %.4g N RMS, %.4g N peak at %.4g ms\n", r->force_rms_error_N,
            r->force_peak_error_N, r->t_force_peak_error_s * 1e3);
    fprintf(fp, "  latency     %.4g us (delay + one PWM period; limit %.4g us)\n", r->latency_s * 1e6,
            lim->latency_s * 1e6);
    fprintf(fp, "  energy      in %.6g J = Joule %.6g + mechanical %.6g + magnetic %.3g (residual %.2g J)\n",
            r->E_in_J, r->E_joule_J, r->E_mech_J, r->dE_mag_J,
            r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J);
    if (tm)
        fprintf(fp, "  loop time   %.3g us worst, %.3g us mean per update, %.3g us per sample (this machine;\n"
                    "              worst of each update's fastest of 20 replays; %.3g us with preemption)\n",
                tm->worst_s * 1e6, tm->mean_s * 1e6, tm->sample_mean_s * 1e6, tm->worst_raw_s * 1e6);
    if (r->pass) {
        fprintf(fp, "  checks      pass\n");
    } else {
        fprintf(fp, "  checks      FAIL:");
        for (int k = 0; k < r->n_failed; k++)
            fprintf(fp, " %s", r->failed[k]);
        fprintf(fp, "\n");
    }
}

/* The plant's L_inc(x, i) table where its L is the FEM's, its Kf(x, i) where its Kf is
 * (docs/transient.md), into lxi and res's notes. */
static void plant_tables(const vc_design *d, const vc_app_transient_opts *o,
                         vc_app_transient_result *res, vc_tran_lxi *lxi)
{
    vc_device_source ls = res->plant_src.l_H.source;
    res->l_table[0] = res->kf_table[0] = '\0';
    vc_ctl_lxi_tran(o->lxi, lxi);
    if (lxi->nx > 0 && ls != VC_DEVICE_FEM) {
        snprintf(res->l_table_skip, sizeof res->l_table_skip,
                 "the plant's L is %s's, not the FEM's: the constant L",
                 ls == VC_DEVICE_ANALYTIC ? "the analytic model" : "plant.l");
        lxi->L_H = NULL;
    }
    if (lxi->kf_N_per_A &&
        (res->plant_src.kf_N_per_A.source != VC_DEVICE_FEM || d->plant.kfx[0])) {
        snprintf(res->kf_table_skip, sizeof res->kf_table_skip,
                 "the plant's Kf is not the FEM's: %s",
                 d->plant.kfx[0] ? "plant.kfx's Kf(x)" : "the constant Kf");
        lxi->kf_N_per_A = NULL;
    }
    if (o->lxi && o->lxi->ny > 0) {
        if (lxi->L_H)
            snprintf(res->l_table, sizeof res->l_table, "%s", o->lxi->note);
        else if (!res->l_table_skip[0])
            snprintf(res->l_table_skip, sizeof res->l_table_skip, "%s", o->lxi->note);
        if (lxi->kf_N_per_A)
            snprintf(res->kf_table, sizeof res->kf_table, "%s", o->lxi->kf_note);
        else if (!res->kf_table_skip[0])
            snprintf(res->kf_table_skip, sizeof res->kf_table_skip, "%s", o->lxi->kf_note);
    }
    if (!lxi->L_H && !lxi->kf_N_per_A)
        lxi->nx = 0;
    res->lxi_ran = lxi->nx > 0 ? o->lxi : NULL;
}

/* One run of the design against the profile; trace: record the loop's events. */
static vc_status run_one(const vc_design *d, const vc_app_transient_opts *o, int trace,
                         vc_app_transient_result *res, vc_error *err)
{
    vc_ctl_opts co = o->co;
    int kn = o->kfx_n, comp = o->kfx_comp;
    const double *ky = o->kfx_y, *kk = o->kfx_k;
    if (kn == 0 && d->plant.kfx[0]) { /* the design's measured table (vc_app_transient_result) */
        vc_status st = vc_ctl_design_kfx(d, res->kfx_from, sizeof res->kfx_from, &kn, &res->kfx_y,
                                         &res->kfx_k, err);
        if (st != VC_OK)
            return st;
        ky = res->kfx_y;
        kk = res->kfx_k;
        comp = 1;
    }
    if (comp) {
        co.kfx_n = kn;
        co.kfx_y_m = ky;
        co.kfx_N_per_A = kk;
    }
    res->co = o->co;
    res->fw = malloc(sizeof *res->fw);
    if (!res->fw)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    /* the device (device.h): the plant's and the controller's Kf and L are the FEM's
     * (Kf at rest, the incremental dpsi/di with the end turns: docs/fem.md,
     * "Inductance") where [plant] / [control] leave them auto, the analytic L only on
     * request; the same numbers `firmware` writes and `run` checks */
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.l_analytic = o->l_analytic;
    dop.design_path = o->design_file;
    vc_device *own = NULL;
    vc_status st = o->device ? VC_OK : vc_device_new(d, &dop, &own, err);
    const vc_device *dev = o->device ? o->device : own;
    if (st == VC_OK) {
        res->plant_src = *vc_device_plant_of(dev);
        res->ctl_src = *vc_device_control(dev);
        vc_device_source ls = res->plant_src.l_H.source;
        res->l_source = ls == VC_DEVICE_GIVEN || ls == VC_DEVICE_MEASURED ? "plant.l"
                                                                          : vc_device_source_str(ls);
        vc_tran_lxi lxi;
        plant_tables(d, o, res, &lxi);
        st = vc_ctl_check_profile(dev, d, &co, kn, ky, kk, lxi.nx ? &lxi : NULL, 1.0, trace,
                                  o->profile, res->fw, &res->pl, &res->lim, &res->r, err);
        /* thermal.magnet_coupling: once more with the plant's magnets at the heat this run's
         * steady rise brings them (one pass; docs/transient.md) */
        res->kf_magnet_factor = 1.0;
        res->magnet_coupling = d->thermal.magnet_coupling;
        res->magnet_rise_K = st == VC_OK ? res->r->T_rise_steady_K : 0.0;
        if (st == VC_OK)
            st = vc_ctl_magnet_kf_factor(dev, res->magnet_rise_K, &res->kf_magnet_factor,
                                         &res->magnet_T_K, err);
        if (st == VC_OK && res->kf_magnet_factor != 1.0) {
            vc_tran_result_free(&res->r);
            st = vc_ctl_check_profile(dev, d, &co, kn, ky, kk, lxi.nx ? &lxi : NULL,
                                      res->kf_magnet_factor, trace, o->profile, res->fw, &res->pl,
                                      &res->lim, &res->r, err);
        }
    }
    vc_device_free(&own);
    return st;
}

/* lxi_auto without a device: the device and its table for this run (res owns the table). */
static vc_status auto_lxi(const vc_design *d, const vc_app_transient_opts *o, vc_device **own,
                          vc_app_transient_opts *oo, vc_app_transient_result *res, vc_error *err)
{
    *oo = *o;
    if (!o->lxi_auto || o->lxi || o->device)
        return VC_OK;
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.l_analytic = o->l_analytic;
    dop.design_path = o->design_file;
    vc_status st = vc_device_new(d, &dop, own, err);
    if (st == VC_OK)
        st = vc_ctl_lxi_for_profiles(*own, &o->profile, 1, &res->lxi, err);
    if (st != VC_OK)
        return st;
    oo->device = *own;
    if (o->kfx_n > 0 && res->lxi.kf_N_per_A) { /* the options' Kf(x) table outranks it */
        free(res->lxi.kf_N_per_A);
        res->lxi.kf_N_per_A = NULL;
        snprintf(res->lxi.kf_note, sizeof res->lxi.kf_note, "the --kfx table outranks it");
    }
    if (res->lxi.ny > 0) {
        oo->lxi = &res->lxi;
    } else {
        snprintf(res->l_table_skip, sizeof res->l_table_skip, "%s", res->lxi.note);
        snprintf(res->kf_table_skip, sizeof res->kf_table_skip, "%s", res->lxi.kf_note);
    }
    return VC_OK;
}

vc_status vc_app_transient(const vc_design *d, const char *design, const vc_app_transient_opts *o_in,
                           vc_app_transient_result *res, vc_error *err)
{
    memset(res, 0, sizeof *res);
    if (o_in->l_analytic &&
        vc_device_supports(d->actuator.kind, "transient --l-analytic", err) != VC_OK)
        return err->status;
    vc_app_transient_opts oa;
    vc_device *own = NULL;
    vc_status st = auto_lxi(d, o_in, &own, &oa, res, err);
    const vc_app_transient_opts *o = &oa;
    if (st == VC_OK)
        st = run_one(d, o, 1, res, err);
    vc_device_free(&own);
    if (st != VC_OK)
        return st;
    if (o->timing) {
        vc_tran_time_loop(res->fw, res->r, 20, &res->tm);
        res->have_timing = 1;
    }
    const char *base = strrchr(o->profile_name, '/');
    base = base ? base + 1 : o->profile_name;
    if (o->trace && (st = vc_tran_trace_file(o->trace, res->r, design, err)) != VC_OK)
        return st;
    if (o->csv && (st = vc_tran_write_csv(o->csv, res->r, err)) != VC_OK)
        return st;
    if (o->plot && (st = vc_tran_write_plots(o->plot, res->r, base, err)) != VC_OK)
        return st;
    return VC_OK;
}

void vc_app_transient_render_text(FILE *hp, const char *design, const vc_app_transient_opts *o,
                                  const vc_app_transient_result *res)
{
    print_human(hp, design, o->profile_name, res->r, res->fw, &res->pl, &res->co, &res->lim,
                res->have_timing ? &res->tm : NULL, res->kfx_from, res->l_source);
    /* where each value comes from (device.h) */
    const vc_device_value *v[4] = {&res->plant_src.kf_N_per_A, &res->plant_src.l_H,
                                   &res->ctl_src.kf_N_per_A, &res->ctl_src.l_H};
    static const char *const W[4] = {"plant Kf", "plant L", "controller Kf", "controller L"};
    for (int k = 0; k < 4; k++)
        fprintf(hp, "  %-13s %s: %s\n", W[k], vc_device_source_str(v[k]->source), v[k]->note);
    if (res->kf_magnet_factor != 1.0 && res->kf_magnet_factor > 0)
        fprintf(hp, "  %-13s the magnets at %.4g degC (magnet.temperature + "
                    "thermal.magnet_coupling %.3g x the coil's steady rise %.3g K of a first "
                    "run): every Kf x %.6f (the FEM at rest there)\n",
                "plant magnets", res->magnet_T_K - 273.15, res->magnet_coupling,
                res->magnet_rise_K, res->kf_magnet_factor);
    const vc_tran_lxi *t = &res->pl.lxi;
    if (res->l_table[0]) {
        double lo = INFINITY, hi = 0.0;
        for (int k = 0; k < t->nx * t->ni; k++) {
            lo = fmin(lo, t->L_H[k]);
            hi = fmax(hi, t->L_H[k]);
        }
        fprintf(hp, "  %-13s fem: L_inc(x, i) %.4g .. %.4g mH from %s\n", "plant L(x, i)",
                lo * 1e3, hi * 1e3, res->l_table);
    }
    else if (res->l_table_skip[0])
        fprintf(hp, "  %-13s none: %s\n", "plant L(x, i)", res->l_table_skip);
    if (res->kf_table[0]) {
        double lo = INFINITY, hi = 0.0;
        for (int k = 0; k < t->nx * t->ni; k++) {
            lo = fmin(lo, t->kf_N_per_A[k]);
            hi = fmax(hi, t->kf_N_per_A[k]);
        }
        fprintf(hp, "  %-13s fem: Kf(x, i) %.4g .. %.4g N/A from %s (instead of Kf(x))\n",
                "plant Kf(x, i)", lo, hi, res->kf_table);
    }
    else if (res->kf_table_skip[0])
        fprintf(hp, "  %-13s none: %s\n", "plant Kf(x, i)", res->kf_table_skip);
    if (o->plot)
        fprintf(hp, "wrote %s_voltage.png (Fig. 12), %s_force.png (Fig. 13), %s_j.png (Fig. 14)\n",
                o->plot, o->plot, o->plot);
    if (o->csv)
        fprintf(hp, "wrote %s\n", o->csv);
    if (o->trace)
        fprintf(hp, "wrote %s (%d loop events)\n", o->trace, res->r->n_events);
}

/* The plant's table as it ran, rows by position: its L (L_H) or its Kf (Kf_N_per_A). */
static cJSON *lxi_json(const vc_tran_lxi *lt, int kf)
{
    cJSON *t = cJSON_CreateObject();
    cJSON_AddItemToObject(t, "y_m", cJSON_CreateDoubleArray(lt->y_m, lt->nx));
    cJSON_AddItemToObject(t, "i_A", cJSON_CreateDoubleArray(lt->i_A, lt->ni));
    cJSON *l = cJSON_AddArrayToObject(t, kf ? "Kf_N_per_A" : "L_H");
    const double *v = kf ? lt->kf_N_per_A : lt->L_H;
    for (int j = 0; j < lt->nx; j++)
        cJSON_AddItemToArray(l, cJSON_CreateDoubleArray(v + j * lt->ni, lt->ni));
    return t;
}

cJSON *vc_app_transient_render_json(const vc_app_transient_result *res)
{
    cJSON *j = result_json(res->r, res->fw, &res->pl, res->have_timing ? &res->tm : NULL,
                           res->l_source, &res->plant_src, &res->ctl_src);
    cJSON *p = j ? cJSON_GetObjectItem(j, "plant") : NULL;
    if (p && res->l_table[0]) { /* only when a table ran: the constant-L output is unchanged */
        cJSON_AddStringToObject(p, "L_table_source", res->l_table);
        cJSON_AddItemToObject(p, "L_table", lxi_json(&res->pl.lxi, 0));
    }
    else if (p && res->l_table_skip[0]) /* a table was looked for: why none ran */
        cJSON_AddStringToObject(p, "L_table_skipped", res->l_table_skip);
    if (p && res->kf_magnet_factor != 1.0 && res->kf_magnet_factor > 0) {
        vc_app_json_num(p, "magnet_temperature_K", res->magnet_T_K);
        vc_app_json_num(p, "magnet_coil_rise_K", res->magnet_rise_K);
        vc_app_json_num(p, "Kf_magnet_factor", res->kf_magnet_factor);
    }
    if (p && res->kf_table[0]) {
        cJSON_AddStringToObject(p, "Kf_table_source", res->kf_table);
        cJSON_AddItemToObject(p, "Kf_table", lxi_json(&res->pl.lxi, 1));
    }
    else if (p && res->kf_table_skip[0])
        cJSON_AddStringToObject(p, "Kf_table_skipped", res->kf_table_skip);
    return j;
}

void vc_app_transient_free(vc_app_transient_result *res)
{
    vc_tran_result_free(&res->r);
    free(res->fw);
    res->fw = NULL;
    free(res->kfx_y);
    free(res->kfx_k);
    res->kfx_y = res->kfx_k = NULL;
    vc_device_lxi_free(&res->lxi);
}

/* ---- sweep ---- */

vc_status vc_app_transient_sweep(vc_design_file *df, const vc_app_transient_opts *o,
                                 const vc_sweep *sw, int set_index,
                                 vc_app_transient_sweep_result *r, vc_error *err)
{
    r->n = 0;
    r->pt = calloc((size_t)sw->steps, sizeof *r->pt);
    if (!r->pt)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int s = 0; s < sw->steps; s++) {
        vc_app_transient_point *p = &r->pt[s];
        p->value_si = vc_sweep_value(sw, s);
        vc_status st = vc_design_set_value(df, sw->index, p->value_si, set_index, err);
        if (st != VC_OK)
            return st;
        r->n = s + 1;
        vc_error e;
        vc_error_clear(&e);
        /* a point that cannot run is a row of the table, not a stop */
        if (run_one(&df->d, o, 0, &p->res, &e) != VC_OK) {
            p->failed = 1;
            vc_error_format(&e, p->msg, sizeof p->msg);
            vc_app_transient_free(&p->res);
        }
    }
    return VC_OK;
}

void vc_app_transient_sweep_render_text(FILE *hp, const char *design, const char *profile,
                                        const vc_sweep *sw, const vc_app_transient_sweep_result *r,
                                        int complete)
{
    fprintf(hp, "%s sweep of %s against %s\n", sw->key, design, profile);
    int kw = (int)strlen(sw->name) > 10 ? (int)strlen(sw->name) : 10;
    fprintf(hp, "%*s %8s %8s %8s %8s %8s %9s %9s  %s\n", kw, sw->name, "V_peak", "i_peak", "j_peak",
            "j_rms", "P_j", "F_err_rms", "F_err_pk", "checks");
    fprintf(hp, "%*s %8s %8s %8s %8s %8s %9s %9s\n", kw, sw->unit, "V", "A", "A/mm2", "A/mm2", "W", "N", "N");
    char plist[1024] = "";
    int n_pass = 0;
    for (int s = 0; s < r->n; s++) {
        const vc_app_transient_point *p = &r->pt[s];
        double v = vc_sweep_display(sw, p->value_si);
        if (p->failed) {
            fprintf(hp, "%*.6g  %s\n", kw, v, p->msg);
            continue;
        }
        const vc_tran_result *t = p->res.r;
        char fails[256] = "";
        for (int k = 0; k < t->n_failed; k++) {
            strncat(fails, k ? "," : "", sizeof fails - strlen(fails) - 1);
            strncat(fails, t->failed[k], sizeof fails - strlen(fails) - 1);
        }
        fprintf(hp, "%*.6g %8.4g %8.4g %8.4g %8.4g %8.4g %9.4g %9.4g  %s\n", kw, v, t->V_peak_V,
                t->i_peak_A, t->j_peak_A_per_m2 * 1e-6, t->j_rms_A_per_m2 * 1e-6, t->P_j_mean_W,
                t->force_rms_error_N, t->force_peak_error_N, t->pass ? "pass" : fails);
        if (t->pass) {
            char one[40];
            snprintf(one, sizeof one, " %.6g", v);
            strncat(plist, one, sizeof plist - strlen(plist) - 1);
            n_pass++;
        }
    }
    if (complete)
        fprintf(hp, "passing %s (%d of %d):%s\n", sw->name, n_pass, sw->steps, n_pass ? plist : " none");
}

cJSON *vc_app_transient_sweep_render_json(const vc_sweep *sw, const vc_app_transient_sweep_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "key", sw->key);
    cJSON *rows = cJSON_AddArrayToObject(root, "rows");
    cJSON *passing = cJSON_AddArrayToObject(root, "passing");
    for (int s = 0; s < r->n; s++) {
        const vc_app_transient_point *p = &r->pt[s];
        double v = vc_sweep_display(sw, p->value_si);
        cJSON *row = cJSON_CreateObject();
        vc_app_json_num(row, "value", v);
        vc_app_json_num(row, "value_si", p->value_si);
        if (p->failed) {
            cJSON_AddStringToObject(row, "error", p->msg);
        } else {
            cJSON_AddItemToObject(row, "result", result_json(p->res.r, p->res.fw, &p->res.pl, NULL, p->res.l_source,
                                                                    &p->res.plant_src, &p->res.ctl_src));
            if (p->res.r->pass)
                cJSON_AddItemToArray(passing, cJSON_CreateNumber(v));
        }
        cJSON_AddItemToArray(rows, row);
    }
    return root;
}

void vc_app_transient_sweep_free(vc_app_transient_sweep_result *r)
{
    for (int s = 0; r->pt && s < r->n; s++)
        vc_app_transient_free(&r->pt[s].res);
    free(r->pt);
    r->pt = NULL;
    r->n = 0;
}
