/* bench_haptic.c - worst-case time of one firmware update with the real-time action
 * model inside (vc_fw_update + vc_fw_action_fmod) on this machine, against the 1 ms
 * budget, on the shipped touches (static dip, soft, double blow) fed as ideal 23 kHz
 * position samples; and the update's floating-point operation count (the static count
 * of docs/haptic.md times the sub-steps). Each update's time is the fastest of REPS
 * replays (a host preemption is not computation); the raw worst is printed beside it.
 * The figures of docs/haptic.md come from it. Prints, never asserts.
 *   bench_haptic [DESIGN]   (default data/designs/grand_key.ini) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "control/control.h"
#include "core/design.h"
#include "profiles/action.h"

enum { REPS = 15 };


static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The shipped touches' updates with stepper fap, the fastest of REPS replays per update:
 * prints one line per touch, returns the worst update (s), -1 on a bad motion. */
static double bench_stepper(const vc_fw_params *fwp, const vc_fw_action_params *fap,
                            const vc_action_params *ap, vc_fw *fw, vc_fw_action *act,
                            long *sub_per_update)
{
    vc_error err;
    vc_error_clear(&err);
    const vc_profile_kind kinds[3] = {VC_PROFILE_STATIC_DIP, VC_PROFILE_SOFT, VC_PROFILE_DOUBLE_BLOW};
    double k_cf = ap->key_actuator_arm_m / ap->key_front_arm_m;
    double worst_all = 0;
    *sub_per_update = 0;
    for (int ki = 0; ki < 3; ki++) {
        vc_gen_opts go;
        vc_gen_opts_default(&go);
        vc_keymotion km;
        if (vc_profile_kind_motion(kinds[ki], ap, &go, &km, &err) != VC_OK)
            return -1;
        double t_end = vc_keymotion_end(&km);
        int nu = (int)(t_end / fwp->update_period_s);
        double *best = malloc((size_t)nu * sizeof(double));
        for (int u = 0; u < nu; u++)
            best[u] = 1e9;
        double raw = 0, sum = 0;
        long subs = 0;
        for (int rep = 0; rep < REPS; rep++) {
            vc_fw_init(fw, fwp);
            vc_fw_action_init(act, fap);
            long js = 0;
            for (int u = 0; u < nu; u++) {
                double t = u * fwp->update_period_s;
                for (; js * fwp->sample_period_s <= t + 1e-12; js++) {
                    double X, V, A;
                    vc_keymotion_eval(&km, js * fwp->sample_period_s, &X, &V, &A);
                    vc_fw_sample_position(fw, k_cf * X);
                }
                long s0 = act->substeps;
                double t0 = now_s();
                volatile double cmd = vc_fw_update(fw, t, vc_fw_action_fmod, act, NULL);
                double dt = now_s() - t0;
                (void)cmd;
                if (act->substeps - s0 > *sub_per_update)
                    *sub_per_update = act->substeps - s0;
                raw = dt > raw ? dt : raw;
                best[u] = dt < best[u] ? dt : best[u];
                if (rep == 0)
                    subs += act->substeps - s0;
            }
        }
        double worst = 0;
        for (int u = 1; u < nu; u++) {
            worst = best[u] > worst ? best[u] : worst;
            sum += best[u];
        }
        worst_all = worst > worst_all ? worst : worst_all;
        printf("  %-12s %5d updates: worst %.1f us, mean %.1f us (raw worst %.1f us), %.0f "
               "sub-steps per update, %.1f ns per sub-step\n",
               vc_profile_kind_str(kinds[ki]), nu, 1e6 * worst, 1e6 * sum / (nu - 1), 1e6 * raw,
               (double)subs / (nu - 1), 1e9 * sum / (double)subs);
        free(best);
    }
    return worst_all;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    const char *path = argc > 1 ? argv[1] : "data/designs/grand_key.ini";
    vc_error err;
    vc_error_clear(&err);
    vc_design_file *df = NULL;
    if (vc_design_load(path, NULL, 0, &df, &err) != VC_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    vc_fw_params fwp;
    vc_tran_params pl;
    vc_action_params ap;
    vc_action_params_default(&ap);
    vc_fw_action_params fap;
    if (vc_ctl_from_design(&df->d, &co, &fwp, &pl, &err) != VC_OK ||
        (df->d.files.action[0] && vc_action_load(df->d.files.action, &ap, &err) != VC_OK) ||
        vc_ctl_action_params(&ap, 0.0, &fap, &err) != VC_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("design %s: update %g ms, sampling %g kHz, action sub-step %.4g us\n", path,
           1e3 * fwp.update_period_s, 1e-3 / fwp.sample_period_s, 1e6 * fap.h_max_s);
    vc_fw *fw = malloc(sizeof *fw);
    vc_fw_action *act = malloc(sizeof *act);
    long sub_per_update = 0, sub_ref = 0;
    double worst_all = bench_stepper(&fwp, &fap, &ap, fw, act, &sub_per_update);
    /* the reference measured in the same run: the semi-implicit Euler of before issue 23
     * at its stability bound (docs/haptic.md) */
    vc_fw_action_params ref = fap;
    ref.implicit = 0;
    ref.h_max_s = vc_ctl_action_substep(&ap, VC_CTL_ACTION_F_MAX_N);
    printf("reference: semi-implicit Euler at its bound, sub-step %.4g us\n", 1e6 * ref.h_max_s);
    double worst_ref = bench_stepper(&fwp, &ref, &ap, fw, act, &sub_ref);
    if (worst_all < 0 || worst_ref < 0)
        return 1;
    printf("worst update %.1f us of the %.0f us budget (%.1f %%) on this machine\n", 1e6 * worst_all,
           1e6 * fwp.update_period_s, 100.0 * worst_all / fwp.update_period_s);
    printf("worst update: linearly implicit %.1f us (%ld steps), semi-implicit reference %.1f us "
           "(%ld sub-steps): x%.2f\n",
           1e6 * worst_all, sub_per_update, 1e6 * worst_ref, sub_ref, worst_ref / worst_all);
    free(fw);
    free(act);
    vc_design_free(&df);
    return 0;
}
