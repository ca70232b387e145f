/* app_haptic_out.c - the rendering of `vcoil haptic` and `vcoil run`'s haptic stage:
 * the summary text, the JSON and the report's section of the simulator's results
 * (haptic/haptic.h, docs/haptic.md). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "app/app.h"
#include "haptic/haptic.h"

#define G VC_GRAVITY_M_PER_S2

/* ---- rendering ---- */

static const char *const ph_names[VC_HAPTIC_NPH] = {"B damper", "C harsh point", "D key bed"};
static const char *const ph_keys[VC_HAPTIC_NPH] = {"B_damper", "C_harsh_point", "D_key_bed"};

void vc_app_haptic_render_text(FILE *fp, const char *design, const vc_haptic_opts *o,
                               const vc_haptic_result *r)
{
    fprintf(fp, "haptic loop of %s: drive %s", design, vc_haptic_drive_str(r->drive));
    if (r->drive == VC_HAPTIC_DIP)
        fprintf(fp, " at %g m/s", o->speed_m_per_s);
    else if (r->drive == VC_HAPTIC_PRESS)
        fprintf(fp, " to %g m/s", o->velocity_m_per_s);
    else
        fprintf(fp, " with %g N", o->force_N);
    fprintf(fp, "%s\n", o->ideal ? " (perfect plant and sensors)" : "");
    fprintf(fp, "  loop: update %g ms, delay %g us (stated delay %g ms), filter window %d, "
                "action sub-step %.3g us, %.3g ms ahead of the sample\n",
            1e3 * r->fw.update_period_s, 1e6 * (r->latency_s - r->fw.update_period_s),
            1e3 * r->latency_s, r->fw.window, 1e6 * r->fap.h_max_s, 1e3 * r->lead_s);
    if (r->fw.po_damping_max_N_s_per_m > 0)
        fprintf(fp, "  passivity controller: damping up to %.4g N s/m at the coil\n",
                r->fw.po_damping_max_N_s_per_m);
    else
        fprintf(fp, "  passivity controller: off\n");
    if (r->kfx_n > 0)
        fprintf(fp, "  plant Kf(x) from plant.kfx = %s (%d points), compensated by the controller\n",
                r->kfx_from, r->kfx_n);
    fprintf(fp, "  F_haptic vs acoustic: RMS %.4g N, peak %.4g N", r->rms_diff_N, r->peak_diff_N);
    if (r->drive == VC_HAPTIC_DIP && r->down_weight_N > 0)
        fprintf(fp, " (static down-weight %.4g N = %.1f g: RMS %.2f %%)", r->down_weight_N,
                1e3 * r->down_weight_N / G, 100.0 * r->rms_diff_N / r->down_weight_N);
    fprintf(fp, "\n  phase starts (key-tip dip, mm): acoustic / prototype / shift\n");
    for (int p = 0; p < VC_HAPTIC_NPH; p++) {
        if (r->ph_ref_m[p] < 0 || r->ph_dev_m[p] < 0) {
            fprintf(fp, "    %-14s not reached (%g / %g)\n", ph_names[p], 1e3 * r->ph_ref_m[p],
                    1e3 * r->ph_dev_m[p]);
            continue;
        }
        fprintf(fp, "    %-14s %.3f / %.3f / %+.3f\n", ph_names[p], 1e3 * r->ph_ref_m[p],
                1e3 * r->ph_dev_m[p], 1e3 * (r->ph_dev_m[p] - r->ph_ref_m[p]));
    }
    if (r->t_letoff_s >= 0 || r->t_letoff_ref_s >= 0)
        fprintf(fp, "  let-off at %.4f s (acoustic %.4f s)\n", r->t_letoff_s, r->t_letoff_ref_s);
    if (r->t_strike_s >= 0 || r->t_strike_ref_s >= 0)
        fprintf(fp, "  string contact at %.4f s, hammer %.4g m/s (acoustic %.4f s, %.4g m/s)\n",
                r->t_strike_s, r->v_strike, r->t_strike_ref_s, r->v_strike_ref);
    if (r->drive == VC_HAPTIC_FINGER) {
        fprintf(fp, "  key-tip trajectory difference RMS %.4g mm; key bed at %.4f s (acoustic %.4f s)\n",
                1e3 * r->traj_rms_m, r->t_bed_s, r->t_bed_ref_s);
        if (r->v_letoff_ref != 0)
            fprintf(fp, "  hammer at let-off %.4g m/s (acoustic %.4g m/s: %+.2f %%)\n", r->v_letoff,
                    r->v_letoff_ref, 100.0 * (r->v_letoff / r->v_letoff_ref - 1.0));
    }
    fprintf(fp, "  energy: device into the key %.4g mJ (%s), acoustic action %.4g mJ\n",
            1e3 * r->W_dev_J, r->W_dev_J <= 0 ? "passive" : "ACTIVE", 1e3 * r->W_ref_J);
    fprintf(fp, "  coil balance: in %.6g mJ = Joule %.6g + mechanical %.6g + magnetic %.6g "
                "(residual %.2g mJ)\n",
            1e3 * r->E_in_J, 1e3 * r->E_joule_J, 1e3 * r->E_mech_J, 1e3 * r->dE_mag_J,
            1e3 * (r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J));
    /* the wall clock of one update is left to tests/bench/bench_haptic (fastest of
     * replays): inside a simulation it mostly measures the host's preemption */
    fprintf(fp, "  %ld updates (%d saturated), %ld action sub-steps (%.0f per update of %.3g ms)\n",
            r->updates, r->n_saturated, r->action_substeps,
            r->updates > 1 ? (double)r->action_substeps / (double)(r->updates - 1) : 0.0,
            1e3 * r->fw.update_period_s);
    if (o->csv)
        fprintf(fp, "  wrote %s\n", o->csv);
    if (o->plot23)
        fprintf(fp, "  wrote %s\n", o->plot23);
    if (o->plot21)
        fprintf(fp, "  wrote %s\n", o->plot21);
}

cJSON *vc_app_haptic_render_json(const vc_haptic_result *r)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "drive", vc_haptic_drive_str(r->drive));
    vc_app_json_num(j, "update_period_s", r->fw.update_period_s);
    vc_app_json_num(j, "stated_delay_s", r->latency_s);
    vc_app_json_num(j, "action_lead_s", r->lead_s);
    vc_app_json_num(j, "po_damping_max_N_s_per_m", r->fw.po_damping_max_N_s_per_m);
    /* the plant and controller the loop ran (device.h), as transient reports them */
    cJSON *pj = cJSON_AddObjectToObject(j, "plant");
    vc_app_json_num(pj, "Kf_N_per_A", r->kf_plant);
    vc_app_json_num(pj, "L_H", r->l_plant);
    vc_app_json_num(pj, "mass_kg", r->m_coil);
    cJSON *cj = cJSON_AddObjectToObject(j, "controller");
    vc_app_json_num(cj, "Kf_N_per_A", r->fw.kf_N_per_A);
    vc_app_json_num(cj, "L_H", r->fw.l_H);
    if (r->kfx_n > 0)
        cJSON_AddStringToObject(j, "plant_kfx", r->kfx_from);
    vc_app_json_num(j, "action_substep_s", r->fap.h_max_s);
    vc_app_json_num(j, "F_haptic_rms_diff_N", r->rms_diff_N);
    vc_app_json_num(j, "F_haptic_peak_diff_N", r->peak_diff_N);
    vc_app_json_num(j, "down_weight_N", r->down_weight_N);
    cJSON *ph = cJSON_AddObjectToObject(j, "phase_start_m");
    for (int p = 0; p < VC_HAPTIC_NPH; p++) {
        cJSON *e = cJSON_AddObjectToObject(ph, ph_keys[p]);
        vc_app_json_num(e, "acoustic_m", r->ph_ref_m[p]);
        vc_app_json_num(e, "prototype_m", r->ph_dev_m[p]);
        vc_app_json_num(e, "shift_m", r->ph_ref_m[p] >= 0 && r->ph_dev_m[p] >= 0
                                           ? r->ph_dev_m[p] - r->ph_ref_m[p]
                                           : (double)NAN);
    }
    vc_app_json_num(j, "t_letoff_s", r->t_letoff_s);
    vc_app_json_num(j, "t_letoff_ref_s", r->t_letoff_ref_s);
    vc_app_json_num(j, "t_strike_s", r->t_strike_s);
    vc_app_json_num(j, "t_strike_ref_s", r->t_strike_ref_s);
    vc_app_json_num(j, "v_strike_m_per_s", r->v_strike);
    vc_app_json_num(j, "v_strike_ref_m_per_s", r->v_strike_ref);
    vc_app_json_num(j, "v_letoff_m_per_s", r->v_letoff);
    vc_app_json_num(j, "v_letoff_ref_m_per_s", r->v_letoff_ref);
    vc_app_json_num(j, "trajectory_rms_diff_m", r->traj_rms_m);
    vc_app_json_num(j, "t_key_bed_s", r->t_bed_s);
    vc_app_json_num(j, "t_key_bed_ref_s", r->t_bed_ref_s);
    vc_app_json_num(j, "W_device_J", r->W_dev_J);
    vc_app_json_num(j, "W_acoustic_J", r->W_ref_J);
    cJSON_AddBoolToObject(j, "passive", r->W_dev_J <= 0);
    vc_app_json_num(j, "E_in_J", r->E_in_J);
    vc_app_json_num(j, "E_joule_J", r->E_joule_J);
    vc_app_json_num(j, "E_mech_J", r->E_mech_J);
    vc_app_json_num(j, "dE_mag_J", r->dE_mag_J);
    cJSON_AddNumberToObject(j, "updates", (double)r->updates);
    cJSON_AddNumberToObject(j, "saturated", r->n_saturated);
    cJSON_AddNumberToObject(j, "action_substeps", (double)r->action_substeps);
    vc_app_json_num(j, "update_time_worst_raw_s", r->worst_update_s); /* wall clock, preemption included */
    return j;
}

void vc_app_haptic_passivity_render_text(FILE *fp, const vc_haptic_passivity *r)
{
    fprintf(fp, "passivity over dip and release (device's net work on the key; <= 0 passive):\n");
    for (int k = 0; k < r->n; k++)
        fprintf(fp, "  %5.3f m/s: device %+.4g mJ (%s), acoustic %+.4g mJ, F_haptic RMS diff %.4g N\n",
                r->speed_m_per_s[k], 1e3 * r->W_dev_J[k], r->W_dev_J[k] <= 0 ? "passive" : "ACTIVE",
                1e3 * r->W_ref_J[k], r->rms_diff_N[k]);
    for (int k = 0; k < r->n_finger; k++)
        fprintf(fp, "  finger %4.3g N: device %+.4g mJ (%s), acoustic %+.4g mJ, hammer at let-off %+.2f %%\n",
                r->finger_N[k], 1e3 * r->W_fdev_J[k], r->W_fdev_J[k] <= 0 ? "passive" : "ACTIVE",
                1e3 * r->W_fref_J[k], 100.0 * r->v_letoff_rel[k]);
    fprintf(fp, "  %s at every speed and press; Z-width: a virtual wall up to %.3g N/m at the key tip is "
                "passive (dip at %g m/s; delay estimate %.3g N/m)\n",
            r->passive ? "passive" : "NOT passive", r->zwidth_N_per_m, r->zwidth_speed_m_per_s,
            r->zwidth_estimate_N_per_m);
}

cJSON *vc_app_haptic_passivity_render_json(const vc_haptic_passivity *r)
{
    cJSON *j = cJSON_CreateObject();
    cJSON *a = cJSON_AddArrayToObject(j, "speeds");
    for (int k = 0; k < r->n; k++) {
        cJSON *e = cJSON_CreateObject();
        vc_app_json_num(e, "speed_m_per_s", r->speed_m_per_s[k]);
        vc_app_json_num(e, "W_device_J", r->W_dev_J[k]);
        vc_app_json_num(e, "W_acoustic_J", r->W_ref_J[k]);
        vc_app_json_num(e, "F_haptic_rms_diff_N", r->rms_diff_N[k]);
        cJSON_AddBoolToObject(e, "passive", r->W_dev_J[k] <= 0);
        cJSON_AddItemToArray(a, e);
    }
    cJSON *fa = cJSON_AddArrayToObject(j, "finger");
    for (int k = 0; k < r->n_finger; k++) {
        cJSON *e = cJSON_CreateObject();
        vc_app_json_num(e, "force_N", r->finger_N[k]);
        vc_app_json_num(e, "W_device_J", r->W_fdev_J[k]);
        vc_app_json_num(e, "W_acoustic_J", r->W_fref_J[k]);
        vc_app_json_num(e, "v_letoff_rel", r->v_letoff_rel[k]);
        cJSON_AddBoolToObject(e, "passive", r->W_fdev_J[k] <= 0);
        cJSON_AddItemToArray(fa, e);
    }
    cJSON_AddBoolToObject(j, "passive", r->passive);
    vc_app_json_num(j, "zwidth_N_per_m", r->zwidth_N_per_m);
    vc_app_json_num(j, "zwidth_speed_m_per_s", r->zwidth_speed_m_per_s);
    vc_app_json_num(j, "zwidth_estimate_N_per_m", r->zwidth_estimate_N_per_m);
    return j;
}

/* ---- vcoil run's haptic stage ---- */

vc_status vc_app_run_haptic_stage(const vc_design *d, const char *design, const char *dir,
                                  FILE *text, vc_app_run_haptic *h, vc_error *err)
{
    snprintf(h->fig23, sizeof h->fig23, "%s/haptic_fig23.png", dir);
    snprintf(h->fig21, sizeof h->fig21, "%s/haptic_fig21.png", dir);
    snprintf(h->fig23f, sizeof h->fig23f, "%s/haptic_finger_fig23.png", dir);
    snprintf(h->figpass, sizeof h->figpass, "%s/haptic_passivity.png", dir);
    snprintf(h->csv, sizeof h->csv, "%s/haptic_dip.csv", dir);
    vc_haptic_opts_default(&h->dip_o);
    h->dip_o.plot23 = h->fig23;
    h->dip_o.plot21 = h->fig21;
    h->dip_o.csv = h->csv;
    vc_status st = vc_haptic_run(d, &h->dip_o, &h->dip, err);
    if (st != VC_OK)
        return st;
    if (text)
        vc_app_haptic_render_text(text, design, &h->dip_o, &h->dip);
    vc_haptic_opts_default(&h->finger_o);
    h->finger_o.drive = VC_HAPTIC_FINGER;
    h->finger_o.plot23 = h->fig23f;
    if ((st = vc_haptic_run(d, &h->finger_o, &h->finger, err)) != VC_OK)
        return st;
    if (text)
        vc_app_haptic_render_text(text, design, &h->finger_o, &h->finger);
    vc_haptic_opts po;
    vc_haptic_opts_default(&po);
    if ((st = vc_haptic_passivity_run(d, &po, NULL, 0, h->figpass, &h->pass, err)) != VC_OK)
        return st;
    if (text)
        vc_app_haptic_passivity_render_text(text, &h->pass);
    return VC_OK;
}

cJSON *vc_app_run_haptic_render_json(const vc_app_run_haptic *h)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddItemToObject(j, "dip", vc_app_haptic_render_json(&h->dip));
    cJSON_AddItemToObject(j, "finger", vc_app_haptic_render_json(&h->finger));
    cJSON_AddItemToObject(j, "passivity", vc_app_haptic_passivity_render_json(&h->pass));
    return j;
}

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

void vc_app_run_haptic_report(FILE *fp, const vc_app_run_haptic *h)
{
    const vc_haptic_result *r = &h->dip;
    fprintf(fp, "<h2>Haptic loop (paper 3.3-3.4, Figs. 21-23)</h2>\n<table>\n");
    fprintf(fp, "<tr><th>dip at 0.01 m/s: F_haptic RMS / peak difference</th><td>%.3g / %.3g N "
                "(%.1f %% of the %.1f g down-weight)</td></tr>\n",
            r->rms_diff_N, r->peak_diff_N,
            r->down_weight_N > 0 ? 100.0 * r->rms_diff_N / r->down_weight_N : 0.0,
            1e3 * r->down_weight_N / G);
    for (int p = 0; p < VC_HAPTIC_NPH; p++)
        fprintf(fp, "<tr><th>phase %s starts (acoustic / prototype)</th><td>%.3f / %.3f mm</td></tr>\n",
                ph_names[p], 1e3 * r->ph_ref_m[p], 1e3 * r->ph_dev_m[p]);
    const vc_haptic_result *f = &h->finger;
    fprintf(fp, "<tr><th>finger %.3g N: hammer at let-off (prototype / acoustic)</th><td>%.4g / %.4g "
                "m/s</td></tr>\n",
            h->finger_o.force_N, f->v_letoff, f->v_letoff_ref);
    fprintf(fp, "<tr><th>finger: key bed reached (prototype / acoustic)</th><td>%.4f / %.4f s</td></tr>\n",
            f->t_bed_s, f->t_bed_ref_s);
    fprintf(fp, "<tr><th>energy into the key over the dip (device / acoustic action)</th><td>%.3g / "
                "%.3g mJ</td></tr>\n",
            1e3 * r->W_dev_J, 1e3 * r->W_ref_J);
    fprintf(fp, "<tr><th>passive over 0.01-0.6 m/s</th><td>%s</td></tr>\n",
            h->pass.passive ? "yes" : "NO");
    fprintf(fp, "<tr><th>Z-width: stiffest passive virtual wall</th><td>%.3g N/m (estimate %.3g)"
                "</td></tr>\n</table>\n",
            h->pass.zwidth_N_per_m, h->pass.zwidth_estimate_N_per_m);
    fprintf(fp, "<p><img src=\"%s\" alt=\"Fig. 23\"> <img src=\"%s\" alt=\"Fig. 21\"></p>\n"
                "<p><img src=\"%s\" alt=\"finger\"> <img src=\"%s\" alt=\"passivity\"></p>\n"
                "<p>Time series: <a href=\"%s\">%s</a></p>\n",
            base_name(h->fig23), base_name(h->fig21), base_name(h->fig23f), base_name(h->figpass),
            base_name(h->csv), base_name(h->csv));
}

void vc_app_run_haptic_free(vc_app_run_haptic *h)
{
    vc_haptic_free(&h->dip);
    vc_haptic_free(&h->finger);
}
