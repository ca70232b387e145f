/* app_profile.c - `vcoil profile gen`, `regulate` and `check`: the text and JSON of the
 * profile tools' results (the engines: proftool/proftool.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "app/app.h"

/* A let-off of Stein's action recorded after the first string contact: the struck hammer
 * outran the pawl (it left the lip by its own speed, t_escape) and flew to the string
 * without being caught again, so the beak passes the lip's corner, the geometric
 * escapement the model records as let-off, only after the strike (seed 001 4.2.3 and its
 * footnote 3; docs/profiles.md, the struck touch). */
static int outrun_letoff(const vc_proftool_gen_result *r, int i)
{
    const vc_action_result *a = r->r;
    return r->ap.kind == VC_ACTION_PZM && a->ev.n_strike > 0 && a->ev.t_escape >= 0.0 &&
           a->ev.t_escape < a->ev.t_strike[0] && a->ev.t_letoff[i] > a->ev.t_strike[0];
}

void vc_app_profile_gen_render_text(FILE *hf, const vc_proftool_gen_result *r)
{
    const vc_action_result *a = r->r;
    const vc_profile_summary *s = &r->s;
    fprintf(hf, "%s: %s, %d samples at %.6g Hz, %.4g s; F peak %.4g N, rms %.4g N\n", r->out,
            vc_profile_kind_str(r->kind), a->profile->n, s->sample_rate_Hz, s->duration_s, s->F_peak_N,
            s->F_rms_N);
    for (int i = 0; i < a->ev.n_letoff && i < VC_ACTION_MAX_EVENTS; i++) {
        if (outrun_letoff(r, i)) { /* a property of the PZM, not a defect (seed 001 4.2.3) */
            fprintf(hf, "  geometric escapement at %.4f s, after string contact: the hammer outran "
                        "the pawl (left the lip at %.4f s, %.3g mm from the string), so the beak "
                        "passes the lip's corner only after the strike\n",
                    a->ev.t_letoff[i], a->ev.t_escape, 1e3 * a->ev.d_escape_m);
            continue;
        }
        fprintf(hf, "  let-off at %.4f s, hammer-string %.3g mm\n", a->ev.t_letoff[i],
                1e3 * a->ev.d_letoff[i]);
    }
    for (int i = 0; i < a->ev.n_strike && i < VC_ACTION_MAX_EVENTS; i++)
        fprintf(hf, "  string contact at %.4f s, hammer %.3g m/s\n", a->ev.t_strike[i],
                a->ev.v_strike[i]);
    if (a->ev.t_impact >= 0.0) {
        fprintf(hf, "  string impact (peak hammer deceleration) at %.4f s", a->ev.t_impact);
        if (a->ev.t_escape >= 0.0)
            fprintf(hf, "; escape %.2f ms before, %.3g mm from the string",
                    1e3 * (a->ev.t_impact - a->ev.t_escape), 1e3 * a->ev.d_escape_m);
        if (a->ev.t_keybottom >= 0.0)
            fprintf(hf, "; key bottom %+.2f ms", 1e3 * (a->ev.t_keybottom - a->ev.t_impact));
        fputc('\n', hf);
    }
    if (r->have_weights)
        fprintf(hf, "  static down-weight %.1f g, up-weight %.1f g at the key front\n", 1e3 * r->down_kg,
                1e3 * r->up_kg);
}

cJSON *vc_app_profile_gen_render_json(const vc_proftool_gen_result *r)
{
    const vc_action_result *a = r->r;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "kind", vc_profile_kind_str(r->kind));
    cJSON_AddStringToObject(j, "file", r->out);
    cJSON_AddNumberToObject(j, "n_samples", a->profile->n);
    vc_app_json_num(j, "duration_s", r->s.duration_s);
    vc_app_json_num(j, "F_peak_N", r->s.F_peak_N);
    vc_app_json_num(j, "F_rms_N", r->s.F_rms_N);
    cJSON *lo = cJSON_AddArrayToObject(j, "letoff_hammer_string_m");
    for (int i = 0; i < a->ev.n_letoff && i < VC_ACTION_MAX_EVENTS; i++)
        cJSON_AddItemToArray(lo, cJSON_CreateNumber(a->ev.d_letoff[i]));
    cJSON *hv = cJSON_AddArrayToObject(j, "hammer_strike_m_per_s");
    for (int i = 0; i < a->ev.n_strike && i < VC_ACTION_MAX_EVENTS; i++)
        cJSON_AddItemToArray(hv, cJSON_CreateNumber(a->ev.v_strike[i]));
    cJSON_AddStringToObject(j, "action", vc_action_kind_str(r->ap.kind));
    if (r->kind == VC_PROFILE_CUSTOM)
        cJSON_AddStringToObject(j, "touch", vc_touch_str(r->touch));
    if (a->ev.t_impact >= 0.0)
        vc_app_json_num(j, "t_impact_s", a->ev.t_impact);
    if (a->ev.t_escape >= 0.0) {
        vc_app_json_num(j, "t_escape_s", a->ev.t_escape);
        vc_app_json_num(j, "escape_hammer_string_m", a->ev.d_escape_m);
    }
    if (a->ev.t_keybottom >= 0.0)
        vc_app_json_num(j, "t_keybottom_s", a->ev.t_keybottom);
    return j;
}

void vc_app_profile_regulate_render_text(FILE *hf, const vc_proftool_regulate_result *r)
{
    fprintf(hf, "falling mass %.3g g; pawl stop (mm), escapement height (mm), hammer at the "
                "string (m/s), works\n",
            1e3 * r->mass_kg);
    for (int i = 0; i < VC_PROFTOOL_REGULATE_N; i++)
        fprintf(hf, "%+8.2f %8.2f %8.2f  %s\n", 1e3 * r->rows[i].shift_m,
                1e3 * r->rows[i].d_escape_m, r->rows[i].v_strike_m_per_s,
                r->rows[i].works ? "yes" : "no");
    if (r->n_works > 1)
        fprintf(hf, "works from %+.2f to %+.2f mm; escapement height %.2f mm per mm of stop "
                    "(seed 001 4.2.1: about 20)\n",
                1e3 * r->lo_m, 1e3 * r->hi_m, r->slope);
}

cJSON *vc_app_profile_regulate_render_json(const vc_proftool_regulate_result *r)
{
    cJSON *j = cJSON_CreateObject();
    vc_app_json_num(j, "mass_kg", r->mass_kg);
    vc_app_json_num(j, "slope", r->slope);
    vc_app_json_num(j, "works_from_m", r->lo_m);
    vc_app_json_num(j, "works_to_m", r->hi_m);
    cJSON *a = cJSON_AddArrayToObject(j, "rows");
    for (int i = 0; i < VC_PROFTOOL_REGULATE_N; i++) {
        cJSON *e = cJSON_CreateObject();
        vc_app_json_num(e, "stop_shift_m", r->rows[i].shift_m);
        vc_app_json_num(e, "escape_hammer_string_m", r->rows[i].d_escape_m);
        vc_app_json_num(e, "hammer_strike_m_per_s", r->rows[i].v_strike_m_per_s);
        cJSON_AddBoolToObject(e, "works", r->rows[i].works);
        cJSON_AddItemToArray(a, e);
    }
    return j;
}

static cJSON *summary_json(const char *path, const vc_profile *p, const vc_profile_summary *s,
                           double m_coil, double g, int have_ej, double R, double Kf,
                           const vc_proftool_paper_cmp *pc)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "file", path);
    cJSON_AddNumberToObject(j, "n_samples", p->n);
    cJSON_AddNumberToObject(j, "source_rows", p->src_n);
    cJSON_AddBoolToObject(j, "resampled", p->resampled);
    cJSON_AddBoolToObject(j, "derived_v", p->derived_v);
    cJSON_AddBoolToObject(j, "derived_a", p->derived_a);
    vc_app_json_num(j, "duration_s", s->duration_s);
    vc_app_json_num(j, "sample_rate_Hz", s->sample_rate_Hz);
    vc_app_json_num(j, "stroke_m", s->stroke_m);
    vc_app_json_num(j, "F_peak_N", s->F_peak_N);
    vc_app_json_num(j, "F_rms_N", s->F_rms_N);
    vc_app_json_num(j, "F_mean_N", s->F_mean_N);
    vc_app_json_num(j, "dFdt_peak_N_per_s", s->dFdt_peak_N_per_s);
    vc_app_json_num(j, "v_peak_m_per_s", s->v_peak_m_per_s);
    vc_app_json_num(j, "a_peak_m_per_s2", s->a_peak_m_per_s2);
    vc_app_json_num(j, "m_coil_kg", m_coil);
    vc_app_json_num(j, "g_m_per_s2", g);
    vc_app_json_num(j, "F_act_peak_N", s->F_act_peak_N);
    vc_app_json_num(j, "F_act_rms_N", s->F_act_rms_N);
    vc_app_json_num(j, "F_act_sq_integral_N2s", s->F_act_sq_integral_N2s);
    if (have_ej) {
        double ej = R / (Kf * Kf) * s->F_act_sq_integral_N2s;
        vc_app_json_num(j, "R_ohm", R);
        vc_app_json_num(j, "Kf_N_per_A", Kf);
        vc_app_json_num(j, "E_j_J", ej);
        vc_app_json_num(j, "P_j_mean_W", s->duration_s > 0 ? ej / s->duration_s : 0.0);
        cJSON *pa = cJSON_AddObjectToObject(j, "paper_actuator");
        vc_app_json_num(pa, "R_ohm", VC_PROFTOOL_PAPER_R_OHM);
        vc_app_json_num(pa, "Kf_N_per_A", VC_PROFTOOL_PAPER_KF_N_PER_A);
        vc_app_json_num(pa, "m_coil_kg", VC_PROFTOOL_PAPER_M_COIL_KG);
        vc_app_json_num(pa, "F_act_sq_integral_N2s", pc->sq_N2s);
        vc_app_json_num(pa, "E_j_J", pc->ej_J);
        vc_app_json_num(pa, "P_j_mean_W", s->duration_s > 0 ? pc->ej_J / s->duration_s : 0.0);
        if (pc->name) {
            cJSON *t1 = cJSON_AddObjectToObject(j, "table1");
            cJSON_AddStringToObject(t1, "profile", pc->name);
            vc_app_json_num(t1, "E_j_J", pc->E_j_J);
            vc_app_json_num(t1, "P_j_mean_W", pc->P_j_W);
            vc_app_json_num(t1, "paper_actuator_ratio", pc->ej_J / pc->E_j_J);
            vc_app_json_num(t1, "ratio", ej / pc->E_j_J);
        }
    }
    return j;
}

static void summary_human(FILE *fp, const char *path, const vc_profile *p,
                          const vc_profile_summary *s, double m_coil, double g, int have_ej,
                          double R, double Kf, const char *ej_source,
                          const vc_proftool_paper_cmp *pc)
{
    fprintf(fp, "%s: %d samples (%d rows%s%s)\n", path, p->n, p->src_n,
            p->resampled ? ", resampled" : "",
            p->derived_v || p->derived_a ? ", v/a derived by the regression filter" : "");
    char why[512];
    double ej_all = have_ej ? R / (Kf * Kf) * s->F_act_sq_integral_N2s : 0;
    if (vc_proftool_nonfinite(s, have_ej, R, Kf, ej_all, why, sizeof why)) { /* no inf or nan as a figure */
        fprintf(fp, "  not summarised: %s\n", why);
        return;
    }
    fprintf(fp, "  duration              %.6g s at %.6g Hz\n", s->duration_s, s->sample_rate_Hz);
    fprintf(fp, "  stroke                %.4g mm (max x %.4g mm)\n", 1e3 * s->stroke_m,
            1e3 * s->x_max_m);
    fprintf(fp, "  force peak / rms      %.4g N / %.4g N (mean %.4g N)\n", s->F_peak_N, s->F_rms_N,
            s->F_mean_N);
    fprintf(fp, "  peak force rate       %.4g N/ms\n", 1e-3 * s->dFdt_peak_N_per_s);
    fprintf(fp, "  peak v / a            %.4g m/s / %.4g m/s2\n", s->v_peak_m_per_s,
            s->a_peak_m_per_s2);
    fprintf(fp, "  F_act = F - m(a + g)  m_coil %.4g g, g %.6g: peak %.4g N, rms %.4g N\n",
            1e3 * m_coil, g, s->F_act_peak_N, s->F_act_rms_N);
    fprintf(fp, "  integral F_act^2 dt   %.6g N^2 s  (E_j = R/Kf^2 times this)\n",
            s->F_act_sq_integral_N2s);
    if (!have_ej)
        return;
    double T = s->duration_s > 0 ? s->duration_s : 1.0;
    double ej = R / (Kf * Kf) * s->F_act_sq_integral_N2s;
    fprintf(fp, "  E_j                   %.4g J, mean Joule power %.4g W (%s: R %.4g ohm, Kf %.4g N/A, coil %.4g g)\n",
            ej, ej / T, ej_source, R, Kf, 1e3 * m_coil);
    /* the same actuator as the line above: no second line, one comparison */
    int same = R == VC_PROFTOOL_PAPER_R_OHM && Kf == VC_PROFTOOL_PAPER_KF_N_PER_A && m_coil == VC_PROFTOOL_PAPER_M_COIL_KG;
    if (!same)
        fprintf(fp, "  E_j paper actuator    %.4g J, mean Joule power %.4g W (R %.4g ohm, Kf %.4g N/A, coil %.4g g; integral %.6g N^2 s)\n",
                pc->ej_J, pc->ej_J / T, VC_PROFTOOL_PAPER_R_OHM, VC_PROFTOOL_PAPER_KF_N_PER_A, 1e3 * VC_PROFTOOL_PAPER_M_COIL_KG,
                pc->sq_N2s);
    if (pc->name && same)
        fprintf(fp, "  paper Table 1 (%s): E_j %.3g J, P_j %.3g W; this profile %+.0f %%\n",
                pc->name, pc->E_j_J, pc->P_j_W, 100.0 * (pc->ej_J / pc->E_j_J - 1.0));
    else if (pc->name)
        fprintf(fp, "  paper Table 1 (%s): E_j %.3g J, P_j %.3g W; paper actuator %+.0f %%, %s %+.0f %%\n",
                pc->name, pc->E_j_J, pc->P_j_W, 100.0 * (pc->ej_J / pc->E_j_J - 1.0), ej_source,
                100.0 * (ej / pc->E_j_J - 1.0));
}

void vc_app_profile_check_render_text(FILE *fp, const vc_proftool_check_opts *o,
                                      const vc_proftool_check_result *r)
{
    for (int k = 0; k < r->n; k++)
        summary_human(fp, o->files[k], r->p[k], &r->s[k], o->m_coil_kg, o->g_m_per_s2, o->have_ej,
                      o->R_ohm, o->Kf_N_per_A, o->ej_source, &r->pc[k]);
}

cJSON *vc_app_profile_check_render_json(const vc_proftool_check_opts *o,
                                        const vc_proftool_check_result *r)
{
    cJSON *arr = r->n > 1 ? cJSON_CreateArray() : NULL;
    for (int k = 0; k < r->n; k++) {
        cJSON *j = summary_json(o->files[k], r->p[k], &r->s[k], o->m_coil_kg, o->g_m_per_s2,
                                o->have_ej, o->R_ohm, o->Kf_N_per_A, &r->pc[k]);
        if (!arr)
            return j;
        cJSON_AddItemToArray(arr, j);
    }
    return arr;
}

