/* transient_out.c - a transient run's files and the firmware loop's timing: the trace
 * as an atomic file, the CSV of every step, the figures of paper Figs. 12-14, and the
 * wall time of vc_fw_update replayed on the recorded trace (transient.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "transient/transient.h"
#include "core/clock.h"
#include "core/csv.h"
#include "core/fileio.h"
#include "plot/plot.h"

/* Wall time of vc_fw_update on this machine: the recorded trace replayed `reps` times
 * through a fresh loop (CLOCK_MONOTONIC around each update). The worst case is the
 * largest over updates of each update's fastest replay, so a preemption of the host
 * process (which a microcontroller does not have) does not count as computation; the
 * raw worst is reported beside it, and the mean is over the same fastest replays. */
static double replay_fmod(double t, double x, double v, double a, void *user)
{
    (void)t;
    (void)x;
    (void)v;
    (void)a;
    return *(const double *)user;
}

void vc_tran_time_loop(const vc_fw_params *fwp, const vc_tran_result *r, int reps, vc_tran_timing *tm)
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
        double t_s0 = vc_clock_s();
        int ku = 0;
        for (int e = 0; e < r->n_events; e++) {
            const vc_tran_event *ev = &r->events[e];
            if (ev->kind == 2) {
                double F = ev->F_mod;
                double t1 = vc_clock_s();
                volatile double u = vc_fw_update(fwm, ev->t, replay_fmod, &F, NULL);
                double dt = vc_clock_s() - t1;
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
        ssum += vc_clock_s() - t_s0;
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

vc_status vc_tran_trace_file(const char *path, const vc_tran_result *r, const char *design,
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

vc_status vc_tran_write_csv(const char *path, const vc_tran_result *r, vc_error *err)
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

vc_status vc_tran_write_plots(const char *prefix, const vc_tran_result *r, const char *title,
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
