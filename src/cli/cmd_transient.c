/* cmd_transient.c - `vcoil transient DESIGN --profile F`: the coil, drive and firmware
 * loop against a profile (paper 2.6 and 3.2), the checks of [limits], Figs. 12-14,
 * the loop's computation time, and turns (or any key) sweeps. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/cli.h"
#include "control/control.h"
#include "core/csv.h"
#include "core/fileio.h"
#include "app/plot.h"

static const char USAGE[] =
    "usage: vcoil transient DESIGN --profile F [--sweep SECTION.KEY=FROM:TO:STEPS]\n"
    "                       [--plot PREFIX] [--csv F.csv] [--trace F.txt] [--filter lr|lr1|kalman]\n"
    "                       [--kalman-q Q] [--law zoh|eq9] [--pwm averaged|switched]\n"
    "                       [--no-dead-comp] [--seed N] [--set S.K=V]... [--json]\n"
    "Runs the firmware loop (Hall pair, regression or Kalman velocity filter, F_act = F_mod -\n"
    "m (a + g), feed-forward V = R i + L di/dt - Kf v; paper eqs. 2, 8, 9) on the coil circuit\n"
    "L di/dt = V - R(T) i + Kf v behind an H-bridge (supply, PWM, dead time), with sensors at\n"
    "their rate, noise and ADC, the update rate and delay, [plant] values that may differ\n"
    "from the controller's [control] ones, and a thermal lump. Checks against [limits]\n"
    "(voltage and current default to the drive's); exit 4 when one fails.\n"
    "--profile F     CSV profile or built-in kind (soft, double-blow)\n"
    "--sweep K=A:B:N run N values of a design key (e.g. coil.turns=150:300:16): table of passes\n"
    "--plot PREFIX   PREFIX_voltage.png (Fig. 12), PREFIX_force.png (Fig. 13), PREFIX_j.png (Fig. 14)\n"
    "--csv F         the time series (t, i, voltage terms, forces, j, T)\n"
    "--trace F       the loop's inputs and outputs, for the host firmware build (tests/firmware)\n"
    "--filter        lr: parabola regression (v and a), lr1: line (a = 0), kalman: constant-acceleration\n"
    "--kalman-q Q    Kalman white-jerk density in m2/s5 (default 1e6)\n"
    "--law           zoh: eq. 9 discretised exactly for a held voltage (default); eq9: backward difference\n"
    "--pwm           averaged (default) or switched: each PWM edge and dead time resolved\n"
    "--no-dead-comp  do not compensate the bridge dead time in the command\n"
    "--seed N        sensor noise seed (default 1)\n"
    "--kfx F.csv     the plant's Kf over the stroke: columns x_m and Kf_N_per_A, or x_m, i_A\n"
    "                and F_N (a `vcoil fem --stroke --csv` table or a bench record; x is the\n"
    "                coil displacement along +y, a press moves it to -x); the controller\n"
    "                keeps its constant Kf, so the force error shows what that costs\n"
    "--kfx-comp      the controller compensates with the same Kf(x) (as `vcoil firmware\n"
    "                --kfx` writes it into the header)\n";

typedef struct {
    const char *profile, *sweep, *plot, *csv, *trace, *kfx;
    vc_ctl_opts co;
    /* the plant's Kf(x) table of --kfx (owned); kfx_comp: the controller's too */
    int kfx_n, kfx_comp;
    double *kfx_y, *kfx_k;
} tran_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    tran_opts *o = user;
    if (strcmp(name, "--profile") == 0)
        o->profile = value;
    else if (strcmp(name, "--sweep") == 0)
        o->sweep = value;
    else if (strcmp(name, "--plot") == 0)
        o->plot = value;
    else if (strcmp(name, "--csv") == 0)
        o->csv = value;
    else if (strcmp(name, "--trace") == 0)
        o->trace = value;
    else if (strcmp(name, "--kfx") == 0)
        o->kfx = value;
    else if (strcmp(name, "--filter") == 0) {
        if (strcmp(value, "lr") == 0) {
            o->co.filter = VC_FW_FILTER_LR;
            o->co.lr_degree = 2;
        } else if (strcmp(value, "lr1") == 0) {
            o->co.filter = VC_FW_FILTER_LR;
            o->co.lr_degree = 1;
        } else if (strcmp(value, "kalman") == 0) {
            o->co.filter = VC_FW_FILTER_KALMAN;
        } else {
            fprintf(stderr, "vcoil: error: --filter: '%s' is not lr, lr1 or kalman\n", value);
            return 1;
        }
    } else if (strcmp(name, "--kalman-q") == 0) {
        char *end;
        o->co.kalman_q = strtod(value, &end);
        if (*end || !(o->co.kalman_q > 0)) {
            fprintf(stderr, "vcoil: error: --kalman-q: '%s' is not a positive number\n", value);
            return 1;
        }
    } else if (strcmp(name, "--law") == 0) {
        if (strcmp(value, "zoh") == 0)
            o->co.law = VC_FW_LAW_ZOH;
        else if (strcmp(value, "eq9") == 0)
            o->co.law = VC_FW_LAW_EQ9;
        else {
            fprintf(stderr, "vcoil: error: --law: '%s' is not zoh or eq9\n", value);
            return 1;
        }
    } else if (strcmp(name, "--pwm") == 0) {
        if (strcmp(value, "averaged") == 0)
            o->co.pwm = VC_TRAN_AVERAGED;
        else if (strcmp(value, "switched") == 0)
            o->co.pwm = VC_TRAN_SWITCHED;
        else {
            fprintf(stderr, "vcoil: error: --pwm: '%s' is not averaged or switched\n", value);
            return 1;
        }
    } else if (strcmp(name, "--kfx-comp") == 0) {
        o->kfx_comp = 1;
    } else if (strcmp(name, "--no-dead-comp") == 0) {
        o->co.dead_comp = 0;
    } else if (strcmp(name, "--seed") == 0) {
        char *end;
        unsigned long long s = strtoull(value, &end, 10);
        if (*end || end == value) {
            fprintf(stderr, "vcoil: error: --seed: '%s' is not a whole number\n", value);
            return 1;
        }
        o->co.seed = s;
    }
    return 0;
}

/* Wall time of vc_fw_update on this machine: the recorded trace replayed `reps` times
 * through a fresh loop (CLOCK_MONOTONIC around each update). The worst case is the
 * largest over updates of each update's fastest replay, so a preemption of the host
 * process (which a microcontroller does not have) does not count as computation; the
 * raw worst is reported beside it, and the mean is over the same fastest replays. */
typedef struct {
    double worst_s, worst_raw_s, mean_s, sample_mean_s;
} fw_timing;

static double replay_fmod(double t, double x, double v, double a, void *user)
{
    (void)t;
    (void)x;
    (void)v;
    (void)a;
    return *(const double *)user;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void time_loop(const vc_fw_params *fwp, const vc_tran_result *r, int reps, fw_timing *tm)
{
    memset(tm, 0, sizeof *tm);
    vc_fw *fwm = malloc(sizeof *fwm);
    double *best = malloc((size_t)(r->n_updates > 0 ? r->n_updates : 1) * sizeof(double));
    if (!fwm || !best) {
        free(fwm);
        free(best);
        return;
    }
    for (int k = 0; k < r->n_updates; k++)
        best[k] = INFINITY;
    double raw = 0, sum = 0, ssum = 0;
    long ns = 0;
    for (int rep = 0; rep < reps; rep++) {
        vc_fw_init(fwm, fwp);
        double t_s0 = now_s();
        int ku = 0;
        for (int e = 0; e < r->n_events; e++) {
            const vc_tran_event *ev = &r->events[e];
            if (ev->kind == 2) {
                double F = ev->F_mod;
                double t1 = now_s();
                volatile double u = vc_fw_update(fwm, ev->t, replay_fmod, &F, NULL);
                double dt = now_s() - t1;
                (void)u;
                if (dt > raw)
                    raw = dt;
                if (ku < r->n_updates && dt < best[ku])
                    best[ku] = dt;
                ku++;
                sum += dt;
            } else {
                if (ev->kind == 0)
                    vc_fw_sample(fwm, ev->a, ev->b);
                else
                    vc_fw_sample_position(fwm, ev->x);
                ns++;
            }
        }
        ssum += now_s() - t_s0;
    }
    double worst = 0, bsum = 0;
    int nb = 0;
    for (int k = 0; k < r->n_updates; k++)
        if (isfinite(best[k])) {
            worst = best[k] > worst ? best[k] : worst;
            bsum += best[k];
            nb++;
        }
    free(fwm);
    free(best);
    tm->worst_s = worst;
    tm->worst_raw_s = raw;
    tm->mean_s = nb ? bsum / nb : 0;
    tm->sample_mean_s = ns ? (ssum - sum) / ns : 0;
}

static vc_status write_trace(const char *path, const vc_tran_result *r, const char *design,
                             vc_error *err)
{
    vc_afile f;
    const char *inputs[1] = {design};
    vc_status st = vc_afile_open(&f, path, inputs, 1, err);
    if (st != VC_OK)
        return st;
    if (vc_tran_trace_write(f.fp, r) != VC_OK) {
        vc_afile_abort(&f);
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot write the trace");
    }
    return vc_afile_commit(&f, err);
}

static vc_status write_csv(const char *path, const vc_tran_result *r, vc_error *err)
{
    enum { NC = 12 };
    const char *names[NC] = {"t_s", "i_A", "V_V", "V_R_V", "V_L_V", "V_emf_V", "F_mod_N",
                             "F_target_N", "F_delivered_N", "F_error_N", "j_A_per_m2", "T_K"};
    double *rows = malloc((size_t)r->n * NC * sizeof(double));
    if (!rows)
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    for (int k = 0; k < r->n; k++) {
        double *w = rows + (size_t)k * NC;
        w[0] = r->t_s[k];
        w[1] = r->i_A[k];
        w[2] = r->V_V[k];
        w[3] = r->V_R_V[k];
        w[4] = r->V_L_V[k];
        w[5] = r->V_emf_V[k];
        w[6] = r->F_mod_N[k];
        w[7] = r->F_target_N[k];
        w[8] = r->F_del_N[k];
        w[9] = r->F_del_N[k] - r->F_target_N[k];
        w[10] = r->j_A_per_m2[k];
        w[11] = r->T_K[k];
    }
    vc_status st = vc_csv_write(path, "vcoil transient: voltage terms are means over [t_k, t_k+1]",
                                names, NC, rows, r->n, err);
    free(rows);
    return st;
}

static vc_status write_plots(const char *prefix, const vc_tran_result *r, const char *title,
                             vc_error *err)
{
    int n = r->n;
    double *buf = malloc((size_t)n * 8 * sizeof(double));
    if (!buf)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for plots");
    double *tms = buf, *err_N = buf + n, *jmm = buf + 2 * n, *jrms = buf + 3 * n;
    for (int k = 0; k < n; k++) {
        tms[k] = 1e3 * r->t_s[k];
        err_N[k] = r->F_del_N[k] - r->F_target_N[k];
        jmm[k] = 1e-6 * r->j_A_per_m2[k];
        jrms[k] = 1e-6 * r->j_rms_A_per_m2;
    }
    char path[1024], t2[256];
    vc_status st;
    vc_figure fig = {t2, "t (ms)", 0, 0, 0};
    /* Fig. 12: voltage decomposition (eq. 4); colours far apart (plot.c's cmap0) */
    vc_series sv[4] = {{"V (bridge mean)", tms, r->V_V, n, VC_LINE_SOLID, 1},
                       {"R i", tms, r->V_R_V, n, VC_LINE_SOLID, 4},
                       {"L di/dt", tms, r->V_L_V, n, VC_LINE_SOLID, 3},
                       {"back-EMF -Kf v", tms, r->V_emf_V, n, VC_LINE_DASHED, 2}};
    vc_panel pv = {"voltage (V)", sv, 4, 0};
    snprintf(t2, sizeof t2, "%s: voltage terms of eq. 4 (Fig. 12)", title);
    snprintf(path, sizeof path, "%s_voltage.png", prefix);
    if ((st = vc_plot_panels(path, &fig, &pv, 1, err)) != VC_OK)
        goto done;
    /* Fig. 13: the profile's F_mod (the paper's red curve), the actuator's target
     * F_act of eq. 8 (its blue one: the gap is the coil's own dynamics) and what the
     * loop delivered; below, delivered - target */
    vc_series sf[3] = {{"F_mod (profile)", tms, r->F_mod_N, n, VC_LINE_SOLID, 2},
                       {"F_act target (eq. 8)", tms, r->F_target_N, n, VC_LINE_SOLID, 1},
                       {"delivered Kf i", tms, r->F_del_N, n, VC_LINE_DASHED, 3}};
    char lab_e[64], lab_j[64];
    snprintf(lab_e, sizeof lab_e, "RMS %.3g N", r->force_rms_error_N);
    vc_series se[1] = {{lab_e, tms, err_N, n, VC_LINE_SOLID, 1}};
    vc_panel pf[2] = {{"force (N)", sf, 3, 0}, {"delivered - target (N)", se, 1, 0}};
    snprintf(t2, sizeof t2, "%s: target and delivered force (Fig. 13)", title);
    snprintf(path, sizeof path, "%s_force.png", prefix);
    if ((st = vc_plot_panels(path, &fig, pf, 2, err)) != VC_OK)
        goto done;
    /* Fig. 14: bundle current density and its RMS */
    snprintf(lab_j, sizeof lab_j, "RMS %.3g A/mm2", r->j_rms_A_per_m2 * 1e-6);
    vc_series sj[2] = {{"j = N i / (h_b l_b)", tms, jmm, n, VC_LINE_SOLID, 1},
                       {lab_j, tms, jrms, n, VC_LINE_DASHED, 2}};
    vc_panel pj = {"j (A/mm2)", sj, 2, 0};
    snprintf(t2, sizeof t2, "%s: coil current density (Fig. 14)", title);
    snprintf(path, sizeof path, "%s_j.png", prefix);
    st = vc_plot_panels(path, &fig, &pj, 1, err);
done:
    free(buf);
    return st;
}

static cJSON *result_json(const vc_tran_result *r, const vc_fw_params *fw, const vc_tran_params *pl,
                          const fw_timing *tm)
{
    cJSON *j = cJSON_CreateObject();
    vc_cli_json_num(j, "V_peak_V", r->V_peak_V);
    vc_cli_json_num(j, "i_peak_A", r->i_peak_A);
    vc_cli_json_num(j, "j_peak_A_per_mm2", r->j_peak_A_per_m2 * 1e-6);
    vc_cli_json_num(j, "j_rms_A_per_mm2", r->j_rms_A_per_m2 * 1e-6);
    vc_cli_json_num(j, "P_j_mean_W", r->P_j_mean_W);
    vc_cli_json_num(j, "T_rise_K", r->T_rise_K);
    vc_cli_json_num(j, "force_rms_error_N", r->force_rms_error_N);
    vc_cli_json_num(j, "force_peak_error_N", r->force_peak_error_N);
    cJSON_AddBoolToObject(j, "pass", r->pass);
    cJSON *f = cJSON_AddArrayToObject(j, "failed_checks");
    for (int k = 0; k < r->n_failed; k++)
        cJSON_AddItemToArray(f, cJSON_CreateString(r->failed[k]));
    vc_cli_json_num(j, "V_applied_peak_V", r->V_applied_peak_V);
    vc_cli_json_num(j, "E_j_J", r->E_j_J);
    vc_cli_json_num(j, "T_rise_steady_K", r->T_rise_steady_K);
    vc_cli_json_num(j, "t_force_peak_error_s", r->t_force_peak_error_s);
    vc_cli_json_num(j, "latency_s", r->latency_s);
    vc_cli_json_num(j, "duration_s", r->duration_s);
    cJSON_AddNumberToObject(j, "updates", r->n_updates);
    cJSON_AddNumberToObject(j, "saturated_updates", r->n_saturated);
    cJSON_AddNumberToObject(j, "samples", r->n_samples);
    cJSON_AddNumberToObject(j, "adc_clipped_samples", r->n_adc_clipped);
    vc_cli_json_num(j, "energy_in_J", r->E_in_J);
    vc_cli_json_num(j, "energy_mech_J", r->E_mech_J);
    vc_cli_json_num(j, "energy_mag_change_J", r->dE_mag_J);
    vc_cli_json_num(j, "energy_residual_J", r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J);
    if (tm) {
        vc_cli_json_num(j, "update_time_worst_s", tm->worst_s);
        vc_cli_json_num(j, "update_time_worst_raw_s", tm->worst_raw_s);
        vc_cli_json_num(j, "update_time_mean_s", tm->mean_s);
        vc_cli_json_num(j, "sample_time_mean_s", tm->sample_mean_s);
    }
    cJSON *c = cJSON_AddObjectToObject(j, "controller");
    vc_cli_json_num(c, "R_ohm", fw->r_ohm);
    vc_cli_json_num(c, "Kf_N_per_A", fw->kf_N_per_A);
    vc_cli_json_num(c, "L_H", fw->l_H);
    vc_cli_json_num(c, "mass_kg", fw->mass_kg);
    cJSON *p = cJSON_AddObjectToObject(j, "plant");
    vc_cli_json_num(p, "R_ohm", pl->r_ref_ohm);
    vc_cli_json_num(p, "R_ref_T_K", pl->t_ref_K);
    vc_cli_json_num(p, "Kf_N_per_A", pl->kf_N_per_A);
    vc_cli_json_num(p, "L_H", pl->l_H);
    vc_cli_json_num(p, "mass_kg", pl->mass_kg);
    vc_cli_json_num(p, "N_turns", pl->turns);
    return j;
}

static void print_human(FILE *fp, const char *design, const char *profile, const vc_tran_result *r,
                        const vc_fw_params *fw, const vc_tran_params *pl, const vc_ctl_opts *co,
                        const vc_tran_limits *lim, const fw_timing *tm)
{
    fprintf(fp, "transient check of %s with %s (paper 2.6, 3.2)\n", design, profile);
    fprintf(fp, "  plant       R %.4g ohm at %.4g degC, Kf %.4g N/A, L %.4g mH, m %.4g g, N %.0f\n",
            pl->r_ref_ohm, pl->t_ref_K - 273.15, pl->kf_N_per_A, pl->l_H * 1e3, pl->mass_kg * 1e3,
            pl->turns);
    if (pl->kfx_n >= 2) {
        double kmin = INFINITY, kmax = 0;
        for (int j = 0; j < pl->kfx_n; j++) {
            kmin = fmin(kmin, pl->kfx_N_per_A[j]);
            kmax = fmax(kmax, pl->kfx_N_per_A[j]);
        }
        fprintf(fp, "              Kf(x) from the table instead: %.4g..%.4g N/A over y = %.4g..%.4g mm "
                    "(%d points)\n",
                kmin, kmax, pl->kfx_y_m[0] * 1e3, pl->kfx_y_m[pl->kfx_n - 1] * 1e3, pl->kfx_n);
    }
    fprintf(fp, "  controller  R %.4g ohm, Kf %.4g N/A, L %.4g mH, m %.4g g; %s filter, %s law\n",
            fw->r_ohm, fw->kf_N_per_A, fw->l_H * 1e3, fw->mass_kg * 1e3,
            co->filter == VC_FW_FILTER_KALMAN ? "Kalman" : (co->lr_degree == 1 ? "line regression" : "parabola regression"),
            co->law == VC_FW_LAW_ZOH ? "ZOH-exact eq. 9" : "eq. 9 (backward difference)");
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

/* One run of the design (with extra overrides) against the profile. */
static vc_status run_one(const vc_design *d, const tran_opts *o, const vc_profile *prof,
                         int trace, vc_fw_params *fw, vc_tran_params *pl, vc_tran_limits *lim,
                         vc_tran_result **r, vc_error *err)
{
    vc_ctl_opts co = o->co;
    if (o->kfx_comp) {
        co.kfx_n = o->kfx_n;
        co.kfx_y_m = o->kfx_y;
        co.kfx_N_per_A = o->kfx_k;
    }
    vc_status st = vc_ctl_from_design(d, &co, fw, pl, err);
    if (st != VC_OK)
        return st;
    pl->record_trace = trace;
    pl->kfx_n = o->kfx_n;
    pl->kfx_y_m = o->kfx_y;
    pl->kfx_N_per_A = o->kfx_k;
    if ((st = vc_tran_run(pl, fw, prof, r, err)) != VC_OK)
        return st;
    vc_ctl_limits_from_design(d, lim);
    vc_tran_check(*r, lim);
    return VC_OK;
}

static int do_sweep(const vc_cli_common *c, const tran_opts *o, const vc_profile *prof)
{
    vc_cli_sweep sw;
    int prc = vc_cli_sweep_parse(o->sweep, &sw);
    if (prc)
        return prc;
    const char *key = sw.key, *unit = sw.unit, *sdot = sw.name - 1;
    int steps = sw.steps;
    FILE *hp = c->json ? stderr : stdout;
    fprintf(hp, "%s sweep of %s against %s\n", key, c->pos[0], o->profile);
    int kw = (int)strlen(sdot + 1) > 10 ? (int)strlen(sdot + 1) : 10;
    fprintf(hp, "%*s %8s %8s %8s %8s %8s %9s %9s  %s\n", kw, sdot + 1, "V_peak", "i_peak", "j_peak",
            "j_rms", "P_j", "F_err_rms", "F_err_pk", "checks");
    fprintf(hp, "%*s %8s %8s %8s %8s %8s %9s %9s\n", kw, unit, "V", "A", "A/mm2", "A/mm2", "W", "N", "N");
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "key", key);
    cJSON *rows = cJSON_AddArrayToObject(root, "rows");
    cJSON *passing = cJSON_AddArrayToObject(root, "passing");
    char plist[1024] = "";
    int n_pass = 0, rc = VC_EXIT_OK;
    for (int s = 0; s < steps; s++) {
        double v_si = vc_cli_sweep_value(&sw, s), v = vc_cli_sweep_display(&sw, v_si);
        char set[256];
        vc_cli_common c2 = *c;
        if ((rc = vc_cli_sweep_add_set(&sw, s, &c2, set, sizeof set)) != 0)
            break;
        vc_design_file *df = NULL;
        if ((rc = vc_cli_load_design(c->pos[0], &c2, &df)) != 0)
            break;
        vc_fw_params fw;
        vc_tran_params pl;
        vc_tran_limits lim;
        vc_tran_result *r = NULL;
        vc_error err;
        vc_error_clear(&err);
        vc_status st = run_one(&df->d, o, prof, 0, &fw, &pl, &lim, &r, &err);
        vc_design_free(&df);
        cJSON *row = cJSON_CreateObject();
        vc_cli_json_num(row, "value", v);
        vc_cli_json_num(row, "value_si", v_si);
        if (st != VC_OK) {
            char msg[1200];
            vc_error_format(&err, msg, sizeof msg);
            fprintf(hp, "%*.6g  %s\n", kw, v, msg);
            cJSON_AddStringToObject(row, "error", msg);
            cJSON_AddItemToArray(rows, row);
            continue;
        }
        char fails[256] = "";
        for (int k = 0; k < r->n_failed; k++) {
            strncat(fails, k ? "," : "", sizeof fails - strlen(fails) - 1);
            strncat(fails, r->failed[k], sizeof fails - strlen(fails) - 1);
        }
        fprintf(hp, "%*.6g %8.4g %8.4g %8.4g %8.4g %8.4g %9.4g %9.4g  %s\n", kw, v, r->V_peak_V,
                r->i_peak_A, r->j_peak_A_per_m2 * 1e-6, r->j_rms_A_per_m2 * 1e-6, r->P_j_mean_W,
                r->force_rms_error_N, r->force_peak_error_N, r->pass ? "pass" : fails);
        cJSON *res = result_json(r, &fw, &pl, NULL);
        cJSON_AddItemToObject(row, "result", res);
        cJSON_AddItemToArray(rows, row);
        if (r->pass) {
            char one[40];
            snprintf(one, sizeof one, " %.6g", v);
            strncat(plist, one, sizeof plist - strlen(plist) - 1);
            cJSON_AddItemToArray(passing, cJSON_CreateNumber(v));
            n_pass++;
        }
        vc_tran_result_free(&r);
    }
    if (!rc)
        fprintf(hp, "passing %s (%d of %d):%s\n", sdot + 1, n_pass, steps, n_pass ? plist : " none");
    if (rc) {
        cJSON_Delete(root);
        return rc;
    }
    if (c->json)
        return vc_cli_print_json(root);
    cJSON_Delete(root);
    return VC_EXIT_OK;
}

int vc_cli_transient(int argc, char **argv);
int vc_cli_transient(int argc, char **argv)
{
    static const char *const own[] = {"--profile", "--sweep", "--plot", "--csv", "--trace",
                                      "--filter", "--kalman-q", "--law", "--pwm", "--seed",
                                      "--kfx", NULL};
    static const char *const flags[] = {"--no-dead-comp", "--kfx-comp", NULL};
    vc_cli_common c;
    tran_opts o;
    memset(&o, 0, sizeof o);
    vc_ctl_opts_default(&o.co);
    int rc = vc_cli_parse(argc, argv, own, flags, &c, on_opt, &o);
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
    if (!o.profile)
        return vc_cli_usage("transient needs --profile F (a CSV profile or a built-in kind: soft, "
                            "double-blow)");
    vc_error err;
    vc_error_clear(&err);
    vc_profile *prof = NULL;
    if (vc_cli_get_profile(o.profile, &prof, &err) != VC_OK)
        return vc_cli_fail(&err);
    if (o.kfx_comp && !o.kfx)
        return vc_cli_usage("--kfx-comp needs --kfx F.csv");
    if (o.kfx && vc_cli_load_kfx(o.kfx, &o.kfx_n, &o.kfx_y, &o.kfx_k, &err) != VC_OK) {
        vc_profile_free(&prof);
        free(o.kfx_y);
        free(o.kfx_k);
        return vc_cli_fail(&err);
    }
    if (o.sweep) {
        rc = do_sweep(&c, &o, prof);
        vc_profile_free(&prof);
        free(o.kfx_y);
        free(o.kfx_k);
        return rc;
    }
    vc_design_file *df = NULL;
    if ((rc = vc_cli_load_design(c.pos[0], &c, &df)) != 0) {
        vc_profile_free(&prof);
        return rc;
    }
    vc_fw_params *fw = malloc(sizeof *fw);
    vc_tran_params pl;
    vc_tran_limits lim;
    vc_tran_result *r = NULL;
    vc_status st = fw ? run_one(&df->d, &o, prof, 1, fw, &pl, &lim, &r, &err)
                      : vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (st != VC_OK) {
        if (err.file[0] == '\0')
            snprintf(err.file, sizeof err.file, "%s", c.pos[0]);
        rc = vc_cli_fail(&err);
        goto done;
    }
    fw_timing tm;
    time_loop(fw, r, 20, &tm);
    const char *base = strrchr(o.profile, '/');
    base = base ? base + 1 : o.profile;
    if (o.trace && (st = write_trace(o.trace, r, c.pos[0], &err)) != VC_OK) {
        rc = vc_cli_fail(&err);
        goto done;
    }
    if (o.csv && (st = write_csv(o.csv, r, &err)) != VC_OK) {
        rc = vc_cli_fail(&err);
        goto done;
    }
    if (o.plot && (st = write_plots(o.plot, r, base, &err)) != VC_OK) {
        rc = vc_cli_fail(&err);
        goto done;
    }
    FILE *hp = c.json ? stderr : stdout;
    print_human(hp, c.pos[0], o.profile, r, fw, &pl, &o.co, &lim, &tm);
    if (o.plot)
        fprintf(hp, "wrote %s_voltage.png (Fig. 12), %s_force.png (Fig. 13), %s_j.png (Fig. 14)\n",
                o.plot, o.plot, o.plot);
    if (o.csv)
        fprintf(hp, "wrote %s\n", o.csv);
    if (o.trace)
        fprintf(hp, "wrote %s (%d loop events)\n", o.trace, r->n_events);
    rc = r->pass ? VC_EXIT_OK : VC_EXIT_CHECK;
    if (c.json) {
        int jr = vc_cli_print_json(result_json(r, fw, &pl, &tm));
        if (jr)
            rc = jr;
    }
done:
    vc_tran_result_free(&r);
    free(fw);
    vc_design_free(&df);
    vc_profile_free(&prof);
    free(o.kfx_y);
    free(o.kfx_k);
    return rc;
}
