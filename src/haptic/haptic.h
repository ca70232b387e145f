/* haptic.h - the haptic simulator behind `vcoil haptic`: the prototype in closed loop (seed 000, 3.3-3.4, Figs.
 * 19-23). The key (with the coil) is driven at its front; Hall pair, noise and ADC feed
 * the firmware loop (firmware/vc_fw.h), whose F_mod is the real-time action model
 * (vc_fw_action); its PWM command drives the coil (RL with back-EMF, exact steps,
 * transient/transient.h vc_tran_rl_step) whose force acts back on the key. The
 * reference is the acoustic action: the adaptive model of profiles/action.h under the
 * same key motion (dip, press), or, for the finger, the same action equations coupled
 * to the key without the device. Method and figures: docs/haptic.md. */
#ifndef VC_HAPTIC_H
#define VC_HAPTIC_H

#include "control/control.h"
#include "core/design.h"
#include "core/error.h"
#include "profiles/action.h"

typedef enum { VC_HAPTIC_DIP = 0, VC_HAPTIC_PRESS = 1, VC_HAPTIC_FINGER = 2 } vc_haptic_drive;
/* "dip", "press", "finger"; VC_ERR_USAGE otherwise. */
vc_status vc_haptic_drive_parse(const char *s, vc_haptic_drive *out, vc_error *err);
const char *vc_haptic_drive_str(vc_haptic_drive d);

typedef struct {
    vc_haptic_drive drive;
    double speed_m_per_s;     /* dip: key-front speed (0.01, the LM1247 of 3.4) */
    double velocity_m_per_s;  /* press: key-front speed at the key bed (0.3) */
    double hold_s;            /* dip: time held at the bottom (0.2 s) */
    /* finger: a mass m behind a spring k and damper c on the key front, pushed by a
     * force F(t) that ramps to force_N over 5 ms, holds hold_s, then lifts (-0.5 N) */
    double force_N, finger_k_N_per_m, finger_c_N_s_per_m, finger_mass_kg, finger_hold_s;
    double key_inertia_kg_m2; /* the key about its balance pivot without the coil; 0: the
                                 action file's key.inertia (2.5e-3 kg m2 for the grand) */
    double model_key_mass_kg; /* the action model's key at the front, on its coupling to
                                 the measured key (vc_ctl_action_key); < 0: its share of
                                 the key's mass; 0 (default): the measured key prescribed */
    int ideal;                /* perfect plant and sensors: no noise, no ADC, plant = model */
    double update_rate_Hz;    /* 0: the design's */
    int filter_window;        /* 0: the design's */
    double delay_s;           /* < 0: the design's */
    double felt_scale;        /* rendered contacts' stiffness factor (1; < 1 softens) */
    double lead_s;            /* the action model runs this far ahead of each sample along
                                 the filter's quadratic; < 0 (default): delay + half an
                                 update; 0: causal */
    double po_damping_N_s_per_m; /* the passivity controller's largest damping at the coil
                                 (vc_fw_params); < 0 (default): the key's and the coil's
                                 mass over two updates; 0: off */
    double wall_k_N_per_m;    /* > 0: render a virtual wall at the front instead of the
                                 action (K (X - wall_at) for X > wall_at; Z-width tests) */
    double wall_at_m;         /* its position (key-front dip), 5 mm; < 0: where the full dip
                                 asks for half the drive's force */
    const char *action;       /* action file; NULL: the design's files.action */
    vc_ctl_opts co;
    const char *csv, *plot23, *plot21; /* files to write, NULL: none */
    /* the device whose plant and controller values the loop runs (device.h; not owned);
     * NULL: built from the design with the FEM (its Kf and L, as transient has them) */
    const vc_device *device;
    const char *trace;        /* the loop's own record for make target's replay (docs/firmware.md):
                                 L lead, then S front rear per sample (ADC counts), U t F_mod u
                                 per update (hex floats); NULL: none */
} vc_haptic_opts;

void vc_haptic_opts_default(vc_haptic_opts *o);

/* Phases of F_haptic(x) (Fig. 23): B damper, C harsh point (jack toe on the let-off
 * button), D key bed; start dips in m, -1 when not reached. */
enum { VC_HAPTIC_PH_B = 0, VC_HAPTIC_PH_C, VC_HAPTIC_PH_D, VC_HAPTIC_NPH };

typedef struct {
    vc_haptic_drive drive;
    vc_action_params ap;
    vc_fw_params fw;
    vc_fw_action_params fap;
    double kf_plant, r_plant, l_plant, m_coil; /* the plant */
    /* the design's plant.kfx (owned; kfx_n 0: none): the plant's Kf(x), compensated by
     * the controller with the same table, as transient and firmware have it */
    int kfx_n;
    double *kfx_y, *kfx_k;
    char kfx_from[VC_PATH_MAX];
    /* series on the output grid (n) */
    int n;
    double dt_s;
    double *t_s, *X_m, *X_ref_m;          /* key-front dip: device, reference */
    double *F_hap_N, *F_hap_ref_N;        /* the force at the key front the driver needs */
    double *F_mod_N, *F_act_calc_N, *F_act_N; /* at the coil: target, eq. 8, rendered (Kf i) */
    double *i_A, *D_m, *D_ref_m;          /* current; hammer-string distance */
    /* figures */
    double down_weight_N;     /* the reference's static down-weight at the front (dip) */
    double rms_diff_N, peak_diff_N;       /* F_haptic device - reference */
    double ph_ref_m[VC_HAPTIC_NPH], ph_dev_m[VC_HAPTIC_NPH];
    double traj_rms_m;        /* finger: key-front trajectory difference */
    double t_bed_s, t_bed_ref_s;           /* time to the key bed, -1: not reached */
    double v_letoff, v_letoff_ref;         /* hammer speed at let-off, m/s (0: none) */
    double t_letoff_s, t_letoff_ref_s, t_strike_s, t_strike_ref_s;
    double v_strike, v_strike_ref;
    /* energy (J): the device's work on the key (> 0: active), the acoustic action's;
     * the coil's electrical balance E_in = E_joule + E_mech + dE_mag */
    double W_key_J;           /* the key bushings' own work on the key (< 0) */
    double W_dev_J, W_ref_J, E_in_J, E_joule_J, E_mech_J, dE_mag_J;
    double latency_s;         /* one update period + delay: the stated delay */
    double lead_s;            /* the action model's lead over the newest sample (opts.lead_s) */
    long updates, action_substeps;
    double worst_update_s;    /* wall time of the slowest vc_fw_update (action inside) */
    int n_saturated;
} vc_haptic_result;

vc_status vc_haptic_run(const vc_design *d, const vc_haptic_opts *o, vc_haptic_result *r,
                        vc_error *err);
void vc_haptic_free(vc_haptic_result *r);

/* Stability (issue 13, 3): net energy into the key over a dip and release at each
 * speed, and the Z-width bound: the stiffest virtual wall rendered passively. */
enum { VC_HAPTIC_MAX_SPEEDS = 16 };
typedef struct {
    int n;
    double speed_m_per_s[VC_HAPTIC_MAX_SPEEDS];
    double W_dev_J[VC_HAPTIC_MAX_SPEEDS], W_ref_J[VC_HAPTIC_MAX_SPEEDS];
    double rms_diff_N[VC_HAPTIC_MAX_SPEEDS];
    /* finger presses (the key free under the finger and the rendered action, then
     * released onto its rest): force, the device's and the acoustic work, hammer speed
     * at let-off against the acoustic (relative) */
    int n_finger;
    double finger_N[VC_HAPTIC_MAX_SPEEDS], W_fdev_J[VC_HAPTIC_MAX_SPEEDS];
    double W_fref_J[VC_HAPTIC_MAX_SPEEDS], v_letoff_rel[VC_HAPTIC_MAX_SPEEDS];
    int passive;              /* every W_dev <= 0, dips and finger presses */
    double zwidth_N_per_m;    /* largest passive wall stiffness at the front */
    double zwidth_speed_m_per_s;
    double zwidth_estimate_N_per_m; /* F_f dip / (tau v dx): delay tau against the bushings */
} vc_haptic_passivity;

/* o: the settings (drive ignored: dip and release at each speed, then finger presses
 * of 1, 2, 5, 10, 20 N); speeds NULL: the default 0.01, 0.05, 0.1, 0.2, 0.4, 0.6 m/s.
 * plot: the passivity figure (NULL none). */
vc_status vc_haptic_passivity_run(const vc_design *d, const vc_haptic_opts *o,
                                  const double *speeds, int n, const char *plot,
                                  vc_haptic_passivity *r, vc_error *err);

#endif
