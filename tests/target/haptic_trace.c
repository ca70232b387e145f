/* haptic_trace.c - host tool of `make target` (docs/firmware.md, "With the action model"):
 * the inputs of the firmware loop WITH the real-time action model, and the double
 * simulation's outputs, for the Cortex-M4F replay.
 *   fwt_haptic header DESIGN OUT.h [ACTION]
 *       the action model's parameters (vc_ctl_action_params of the design's action
 *       file, or of ACTION: the grand or Stein's PZM; firmware/vc_fw.h
 *       vc_fw_action_params) as one #define each and
 *       VC_FW_ACTION_PARAMS_INIT, in the style of `vcoil firmware`'s actuator_params.h
 *   fwt_haptic trace DESIGN dip|press|finger OUT.trace [ACTION]
 *       the key motion of `vcoil haptic --drive dip` (0.01 m/s, hold 0.2 s) or
 *       `--drive press` (0.3 m/s at the key bed) at the key front, as the Hall pair's
 *       ADC counts at the sensor rate with the design's noise (the transient's sensor
 *       model, transient/transient.h), and at each update the double simulation of the
 *       same loop and stepper: `U t F_mod u` (the format of `vcoil transient --trace`).
 * The loop's parameters are the generated actuator_params.h (compiled in), so the double
 * simulation runs exactly what the target's header holds. The key motion is imposed
 * (dip and press are position drives), so the loop's outputs do not feed back into its
 * inputs and an open-loop replay of the trace reproduces the closed loop's commands. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "actuator_params.h"
#include "haptic/haptic.h"
#include "control/control.h"
#include "core/design.h"
#include "profiles/action.h"

static const vc_fw_params P = VC_FW_PARAMS_INIT;

static int load(const char *path, const char *action, vc_design_file **df, vc_action_params *ap,
                vc_fw_action_params *fap, vc_tran_params *pl)
{
    vc_error err;
    vc_error_clear(&err);
    vc_action_params_default(ap);
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    vc_fw_params fw;
    vc_device *dev = NULL; /* the plant `vcoil firmware` wrote the header for (device.h) */
    int bad = vc_design_load(path, NULL, 0, df, &err) != VC_OK;
    if (!bad && !action && (*df)->d.files.action[0])
        action = (*df)->d.files.action;
    bad = bad || (action && vc_action_load(action, ap, &err) != VC_OK) ||
          vc_device_new(&(*df)->d, NULL, &dev, &err) != VC_OK ||
          vc_ctl_from_device(dev, &co, &fw, pl, &err) != VC_OK ||
          vc_ctl_action_params(ap, 0.0, fap, &err) != VC_OK;
    /* the model key as vcoil haptic's by default (haptic.c setup): the key's and the
     * coil's mass at the front */
    vc_haptic_opts ho;
    vc_haptic_opts_default(&ho);
    if (!bad) {
        double kc = ap->key_actuator_arm_m / ap->key_front_arm_m;
        double m_front = ap->key_inertia / (ap->key_front_arm_m * ap->key_front_arm_m) +
                         pl->mass_kg * kc * kc;
        bad = vc_ctl_action_key(fap, m_front, ho.model_key_mass_kg, &err) != VC_OK;
    }
    vc_device_free(&dev);
    if (bad) {
        fprintf(stderr, "fwt_haptic: %s: %s\n", path, err.msg);
        return -1;
    }
    return 0;
}

/* ---- the parameter header ---- */

typedef struct {
    const char *name, *field, *unit;
    double v;
} def;

static int write_header(const char *out, const char *design, const vc_fw_action_params *a)
{
    static const char *const cname[6] = {"CAP", "JACK", "RAIL", "STRING", "BC", "DAMPER"};
    const def d[] = {
        {"LF", "Lf", "m", a->Lf}, {"R_CAP", "r_cap", "m", a->r_cap},
        {"R_ACT", "r_act", "m", a->r_act}, {"DIP", "dip", "m", a->dip},
        {"W_I", "w_I", "kg m2", a->w_I}, {"W_MD", "w_md", "kg m", a->w_md},
        {"W_RC", "w_rc", "m", a->w_rc}, {"W_RJ", "w_rj", "m", a->w_rj},
        {"W_TF", "w_Tf", "N m", a->w_Tf}, {"H_M", "h_m", "kg", a->h_m},
        {"H_I", "h_I", "kg m2", a->h_I}, {"H_RCOM", "h_rcom", "m", a->h_rcom},
        {"H_LS", "h_Ls", "m", a->h_Ls}, {"H_RR", "h_rr", "m", a->h_rr},
        {"H_RT", "h_rt", "m", a->h_rt}, {"H_BLOW", "h_blow", "m", a->h_blow},
        {"H_TF", "h_Tf", "N m", a->h_Tf}, {"RAIL_GAP", "rail_gap", "m", a->rail_gap},
        {"LETOFF", "letoff", "m", a->letoff}, {"TRIP", "trip", "m", a->trip},
        {"ESC_FRICTION", "esc_friction", "1", a->esc_friction},
        {"REP_PRELOAD", "rep_preload", "N", a->rep_preload}, {"REP_K", "rep_k", "N/m", a->rep_k},
        {"REP_FREE", "rep_free", "m", a->rep_free}, {"REP_DROP", "rep_drop", "m", a->rep_drop},
        {"BC_CHECK", "bc_check", "m", a->bc_check}, {"BC_GAIN", "bc_gain", "1", a->bc_gain},
        {"BC_ENGAGE_FRAC", "bc_engage_frac", "1", a->bc_engage_frac},
        {"BC_HOLD", "bc_hold", "N", a->bc_hold}, {"BC_RELEASE", "bc_release", "m", a->bc_release},
        {"D_M", "d_m", "kg", a->d_m}, {"D_ARM", "d_arm", "m", a->d_arm},
        {"D_ENGAGE", "d_engage", "m", a->d_engage}, {"OMEGA_EPS", "omega_eps", "rad/s", a->omega_eps},
        {"G", "g", "m/s2", a->g}, {"H_MAX", "h_max_s", "s", a->h_max_s},
        {"PZ_RK", "pz_rk", "m", a->pz_rk}, {"PZ_RB", "pz_rb", "m", a->pz_rb},
        {"PZ_RL", "pz_rl", "m", a->pz_rl}, {"PZ_GAP", "pz_gap", "m", a->pz_gap},
        {"PZ_OVERHANG", "pz_overhang", "m", a->pz_overhang}, {"PZ_CE", "pz_ce", "m", a->pz_ce},
        {"PZ_EDGE", "pz_edge", "m", a->pz_edge}, {"PZ_MU", "pz_mu", "1", a->pz_mu},
        {"PZ_PRELOAD", "pz_preload", "N", a->pz_preload}, {"PZ_K", "pz_k", "N/m", a->pz_k},
        {"KEY_M", "key_m", "kg", a->key_m}, {"KEY_K", "key_k", "N/m", a->key_k},
        {"KEY_C", "key_c", "N s/m", a->key_c}, {"KEY_FF", "key_ff", "1", a->key_ff},
    };
    FILE *fp = fopen(out, "w");
    if (!fp) {
        perror(out);
        return -1;
    }
    fprintf(fp, "/* fw_action_params.h - the real-time action model's parameters (vc_fw.h\n"
                " * vc_fw_action_params) of %s, written by tests/target/haptic_trace.c.\n"
                " * Use: static const vc_fw_action_params A = VC_FW_ACTION_PARAMS_INIT; */\n"
                "#ifndef FW_ACTION_PARAMS_H\n#define FW_ACTION_PARAMS_H\n\n",
            design);
    size_t n = sizeof d / sizeof d[0];
    for (size_t k = 0; k < n; k++)
        fprintf(fp, "#define VC_FWA_%-16s %.17g /* %s */\n", d[k].name, d[k].v, d[k].unit);
    for (int c = 0; c < 6; c++) {
        char nm[32];
        snprintf(nm, sizeof nm, "CK_%s", cname[c]);
        fprintf(fp, "#define VC_FWA_%-16s %.17g /* N/m^p */\n", nm, a->cK[c]);
        snprintf(nm, sizeof nm, "CALPHA_%s", cname[c]);
        fprintf(fp, "#define VC_FWA_%-16s %.17g /* s/m */\n", nm, a->calpha[c]);
        snprintf(nm, sizeof nm, "CP2_%s", cname[c]);
        fprintf(fp, "#define VC_FWA_%-16s %d /* 2 p */\n", nm, a->cp2[c]);
    }
    fprintf(fp, "#define VC_FWA_%-16s %d /* 1: linearly implicit stepper */\n", "IMPLICIT",
            a->implicit);
    fprintf(fp, "#define VC_FWA_%-16s %d /* 0 grand, 1 Stein's PZM */\n", "KIND", a->kind);
    fprintf(fp, "\n#define VC_FW_ACTION_PARAMS_INIT { \\\n");
    for (size_t k = 0; k < n; k++)
        fprintf(fp, "    .%s = (vc_fw_real)VC_FWA_%s, \\\n", d[k].field, d[k].name);
    fprintf(fp, "    .implicit = VC_FWA_IMPLICIT, \\\n    .kind = VC_FWA_KIND, \\\n");
    const char *arr[3] = {"cK", "calpha", "cp2"}, *pre[3] = {"CK", "CALPHA", "CP2"};
    for (int j = 0; j < 3; j++) {
        fprintf(fp, "    .%s = {", arr[j]);
        for (int c = 0; c < 6; c++)
            fprintf(fp, "%sVC_FWA_%s_%s", c ? ", " : "", pre[j], cname[c]);
        fprintf(fp, "}%s \\\n", j < 2 ? "," : "");
    }
    fprintf(fp, "}\n\n#endif\n");
    if (fclose(fp) != 0) {
        perror(out);
        return -1;
    }
    return 0;
}

/* ---- the trace ---- */

/* splitmix64 (Steele, Lea & Flood, OOPSLA 2014) and Box-Muller: the sensor noise. */
static double u01(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}

static double gauss(unsigned long long *s)
{
    double a = u01(s), b = u01(s);
    return sqrt(-2.0 * log(a)) * cos(2.0 * 3.14159265358979323846 * b);
}

/* The Hall pair's two ADC counts at coil position x (transient/transient.h: each sensor
 * with Gaussian noise of sqrt(2) noise_m, an ADC of adc_bits over [0, Vfs]). */
static void counts(const vc_tran_params *pl, unsigned long long *s, double x, int *cf, int *cr)
{
    double sd = sqrt(2.0) * pl->noise_m;
    double nf = sd > 0 ? sd * gauss(s) : 0, nr = sd > 0 ? sd * gauss(s) : 0;
    double top = ldexp(1.0, pl->adc_bits) - 1.0, vfs = pl->adc_fullscale_V;
    double lsb = vfs / (top + 1.0);
    double uf = vfs * (0.5 + (x + nf - pl->hall_center_m) / pl->range_m);
    double ur = vfs * (0.5 - (x + nr - pl->hall_center_m) / pl->range_m);
    *cf = (int)fmin(fmax(floor(uf / lsb), 0.0), top);
    *cr = (int)fmin(fmax(floor(ur / lsb), 0.0), top);
}

/* vcoil haptic's position drives (src/haptic/haptic.c, docs/haptic.md): the full dip
 * at v and back with 0.2 s ramps at 0.01 m/s and a 0.2 s hold; the pressed touch
 * accelerating over 1.4 dip / v to v at the key bed, held 0.15 s, released at 0.2 m/s. */
static int motion(const vc_action_params *ap, const char *drive, vc_keymotion *km)
{
    vc_error err;
    vc_error_clear(&err);
    vc_keymotion_init(km);
    double dip = ap->key_dip_m;
    vc_status st;
    if (strcmp(drive, "dip") == 0) {
        double v = 0.01, ramp = fmin(0.2, 0.2 * dip / v);
        st = vc_keymotion_add(km, 0.05, 0.0, &err);
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, dip, v, ramp, 0.5 * ramp, &err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.2, 0.0, &err);
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, 0.0, v, ramp, 0.5 * ramp, &err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.2, 0.0, &err);
    } else if (strcmp(drive, "press") == 0) {
        double v = 0.3;
        st = vc_keymotion_add(km, 0.005, 0.0, &err);
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, dip, v, 1.4 * dip / v, 0.003, &err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.15, 0.0, &err);
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, 0.0, 0.2, 0.005, 0.005, &err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.1, 0.0, &err);
    } else {
        fprintf(stderr, "fwt_haptic: drive '%s' is not dip or press\n", drive);
        return -1;
    }
    if (st != VC_OK) {
        fprintf(stderr, "fwt_haptic: %s\n", err.msg);
        return -1;
    }
    return 0;
}

static int write_trace(const char *out, const vc_action_params *ap, const vc_fw_action_params *fap,
                       const vc_tran_params *pl, const char *drive)
{
    vc_keymotion km;
    if (motion(ap, drive, &km) != 0)
        return -1;
    vc_fw *fw = malloc(sizeof *fw);
    vc_fw_action *act = malloc(sizeof *act);
    FILE *fp = fopen(out, "w");
    int rc = -1;
    if (!fw || !act || !fp) {
        perror(out);
        goto done;
    }
    if (vc_fw_action_init(act, fap) != 0) {
        fprintf(stderr, "fwt_haptic: the action model's rest was not found\n");
        goto done;
    }
    vc_fw_init(fw, &P);
    fprintf(fp, "# fwt_haptic trace (%s): S front rear (ADC counts) | U t F_mod u; the loop with "
                "the real-time action model, double\n",
            drive);
    unsigned long long seed = pl->seed;
    double k_cf = ap->key_actuator_arm_m / ap->key_front_arm_m; /* front -> coil */
    double h = P.sample_period_s, T = P.update_period_s, t_end = vc_keymotion_end(&km);
    /* vcoil haptic's settled start: the filter full of the rest position first */
    for (int k = 0; k < P.window + 1; k++) {
        int a, b;
        counts(pl, &seed, 0.0, &a, &b);
        vc_fw_sample(fw, a, b);
        fprintf(fp, "S %d %d\n", a, b);
    }
    long js = 1;
    int nu = (int)floor(t_end / T + 1e-9);
    for (int u = 0; u <= nu; u++) {
        double t = u * T;
        for (; js * h <= t + 1e-12; js++) {
            double X, V, A;
            int a, b;
            vc_keymotion_eval(&km, js * h, &X, &V, &A);
            counts(pl, &seed, k_cf * X, &a, &b);
            vc_fw_sample(fw, a, b);
            fprintf(fp, "S %d %d\n", a, b);
        }
        vc_fw_out o;
        double cmd = vc_fw_update(fw, t, vc_fw_action_fmod, act, &o);
        fprintf(fp, "U %a %a %a\n", t, o.F_mod_N, cmd);
    }
    if (fclose(fp) == 0)
        rc = 0;
    fp = NULL;
    printf("%s: %d updates, %ld sub-steps (%.1f per update), sub-step <= %.4g us\n", out, nu + 1,
           act->substeps, (double)act->substeps / nu, 1e6 * fap->h_max_s);
done:
    if (fp)
        fclose(fp);
    free(fw);
    free(act);
    return rc;
}

/* The finger drive (5 N, vcoil haptic --drive finger): the key moves under the finger and
 * the rendered force, so the trace is the closed loop's own record (vc_app_haptic's
 * trace: the lead, every sample's counts, every update's F_mod and command), replayed
 * open loop: the target's float build must reproduce the host float build's bits on it.
 * Its commands come from vcoil haptic's loop (averaged bridge, no dead-time
 * compensation), not from the header's, so the distance to them is only reported. */
static int write_finger(const char *out, const vc_design_file *df, const char *action)
{
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.drive = VC_HAPTIC_FINGER;
    o.action = action;
    o.trace = out;
    vc_haptic_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_haptic_run(&df->d, &o, &r, &err);
    if (st != VC_OK) {
        fprintf(stderr, "fwt_haptic: finger: %s\n", err.msg);
        return -1;
    }
    printf("%s: %ld updates, %ld sub-steps\n", out, r.updates, r.action_substeps);
    vc_haptic_free(&r);
    return 0;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    int hdr = (argc == 4 || argc == 5) && strcmp(argv[1], "header") == 0;
    int trc = (argc == 5 || argc == 6) && strcmp(argv[1], "trace") == 0;
    if (!hdr && !trc) {
        fprintf(stderr, "usage: fwt_haptic header DESIGN OUT.h [ACTION] | "
                        "trace DESIGN dip|press|finger OUT [ACTION]\n");
        return 2;
    }
    const char *action = argc == (hdr ? 5 : 6) ? argv[argc - 1] : NULL;
    vc_design_file *df = NULL;
    vc_action_params ap;
    vc_fw_action_params fap;
    vc_tran_params pl;
    int rc = load(argv[2], action, &df, &ap, &fap, &pl);
    if (rc == 0)
        rc = hdr ? write_header(argv[3], argv[2], &fap)
             : strcmp(argv[3], "finger") == 0 ? write_finger(argv[4], df, action)
                                               : write_trace(argv[4], &ap, &fap, &pl, argv[3]);
    vc_design_free(&df);
    return rc == 0 ? 0 : 1;
}
