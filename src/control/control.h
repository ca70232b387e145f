/* control.h - host side of the firmware loop: its parameters from a design, the plant
 * and sensors the transient check simulates, and the actuator_params.h export. */
#ifndef VC_CONTROL_H
#define VC_CONTROL_H

#include <stdio.h>

#include "firmware/vc_fw.h"
#include "core/design.h"
#include "core/error.h"
#include "device/device.h"
#include "transient/transient.h"

/* Choices no design key holds yet (command-line options). */
typedef struct {
    vc_fw_filter filter;          /* regression (default) or Kalman */
    int lr_degree;                /* 1 line, 2 parabola (default: a from the fit) */
    double kalman_q;              /* white-jerk density, m2/s5; 1e6 */
    vc_fw_law law;                /* ZOH-exact (default) or eq. 9 as printed */
    int dead_comp;                /* 1: compensate the dead time (default) */
    double adc_fullscale_V;       /* 3.3 V */
    double hall_center_m;         /* sensor pair centred on x = 0 (the key at rest) */
    vc_tran_pwm pwm;              /* averaged (default) or switch-resolved */
    unsigned long long seed;      /* sensor noise; 1 */
    /* the controller's Kf over the stroke (compensation), y along +y as in
     * vc_tran_params; kfx_n = 0: constant Kf. Put onto the firmware's uniform grid:
     * copied when already uniform with at most VC_FW_MAX_KFX points, else resampled
     * linearly onto VC_FW_MAX_KFX points. The caller owns the arrays. */
    int kfx_n;
    const double *kfx_y_m, *kfx_N_per_A;
} vc_ctl_opts;

void vc_ctl_opts_default(vc_ctl_opts *o);

/* The firmware's filter as a word: lr (parabola regression, v and a), lr1 (line
 * regression, a = 0) or kalman; parse sets o->filter and o->lr_degree. VC_ERR_USAGE
 * "--filter: 'x' is not lr, lr1 or kalman" otherwise. */
vc_status vc_ctl_filter_parse(const char *s, vc_ctl_opts *o, vc_error *err);
const char *vc_ctl_filter_str(const vc_ctl_opts *o);
/* The feed-forward law as a word: zoh (exact for a held voltage) or eq9 (as printed). */
vc_status vc_ctl_law_parse(const char *s, vc_fw_law *out, vc_error *err);
const char *vc_ctl_law_str(vc_fw_law law);

/* The controller's parameters and the simulated plant from a device (device.h): the
 * plant is vc_device_plant_of (the model - the FEM's Kf and L where it ran - with the
 * design's [plant] values), the controller's Kf, R and L vc_device_control (the model
 * with [control]), its mass the model's; [drive], [sensors], [thermal] of the device's
 * design the rest. VC_ERR_INPUT naming the value when a Kf or L is missing (a round
 * device without the FEM has no L). */
vc_status vc_ctl_from_device(const vc_device *dev, const vc_ctl_opts *o, vc_fw_params *fw,
                             vc_tran_params *plant, vc_error *err);
/* The same on the analytic model alone (a device built without the FEM: eq. 7's Kf,
 * the ideal-iron L; round: the disc circuit's Bl and no L, so plant.l and control.l
 * must be given). For tests and tools that want the closed forms; the commands build
 * the device with the FEM. */
vc_status vc_ctl_from_design(const vc_design *d, const vc_ctl_opts *o, vc_fw_params *fw,
                             vc_tran_params *plant, vc_error *err);

/* The check limits of a design's [limits] (none -> the drive's voltage and current;
 * latency -> one update period, the paper's "act within 1 ms" at 1 kHz, 2.1.1). */
void vc_ctl_limits_from_design(const vc_design *d, vc_tran_limits *lim);

/* One transient check of a profile on a device, as `vcoil transient` runs it: the plant
 * and the controller from the device (vc_ctl_from_device with o; the controller's Kf(x)
 * compensation is o's kfx), the plant's Kf(x) the table kfx_n, kfx_y_m, kfx_N_per_A
 * (0 points: constant Kf; not owned), the plant's L_inc(x, i) and Kf(x, i) tables lxi
 * (transient.h; NULL: the constant L and the Kf(x) table; not owned), the plant's every Kf
 * times kf_magnet_factor (vc_ctl_magnet_kf_factor; 1: none), the loop run (vc_tran_run;
 * trace: keep its record) and checked against d's [limits] (vc_ctl_limits_from_design).
 * fw, plant and lim are the caller's; *r too (vc_tran_result_free), also after an error. */
vc_status vc_ctl_check_profile(const vc_device *dev, const vc_design *d, const vc_ctl_opts *o,
                               int kfx_n, const double *kfx_y_m, const double *kfx_N_per_A,
                               const vc_tran_lxi *lxi, double kf_magnet_factor, int trace,
                               const vc_profile *prof, vc_fw_params *fw,
                               vc_tran_params *plant, vc_tran_limits *lim, vc_tran_result **r,
                               vc_error *err);

/* thermal.magnet_coupling = k: the plant's magnets at T_m = magnet.temperature + k
 * coil_rise_K (vc_design_magnet_temperature; the coil's steady rise), their Br and so the
 * field by the grade's temperature coefficient (docs/fem.md, "The coil's heat in the
 * magnets"): *factor = Kf(T_m) / Kf, both the FEM's at rest and the design current (the
 * device's model, and a device of the design with the magnets at T_m: one more solve),
 * *T_m_K. *factor 1 (no solve) where k is 0 or the plant's Kf is not the FEM's (a given
 * plant.kf, a measured plant.kfx: they were measured as the magnets were). */
vc_status vc_ctl_magnet_kf_factor(const vc_device *dev, double coil_rise_K, double *factor,
                                  double *T_m_K, vc_error *err);

/* The sizing's loop response (size.h vc_size_loop_fn, control_size.c): the closed loop's
 * peak current on each profile for design d, as `vcoil run`'s transient check runs it
 * (a device with the FEM's Kf at rest and L; the plant's and the controller's Kf(x) the
 * sizing's kf_rel times Kf at rest, unless [plant] / [control] give Kf; no L(x, i)
 * table). user is unused. */
vc_status vc_ctl_size_loop(const vc_design *d, const double *x_m, const double *kf_rel, int nk,
                           const vc_profile *const *prof, int n, double *i_peak_A, void *user, vc_error *err);

/* Write the parameters as a C header (every value %.17g, its unit in a comment).
 * source names the design in the header's first lines. */
vc_status vc_ctl_header_write(FILE *fp, const vc_fw_params *fw, const vc_tran_params *plant,
                              const char *source);

/* ---- the real-time action model's parameters (firmware/vc_fw.h vc_fw_action) ---- */

#include "profiles/action.h"

/* The firmware action model's parameters from profiles' action (control_action.c):
 * h_max_s 0 picks the default step VC_CTL_ACTION_STEP_S (Stein's: VC_CTL_ACTION_STEP_PZM_S);
 * the stepper is linearly implicit
 * (implicit = 1; 0 is the semi-implicit Euler of before, stable below vc_ctl_action_substep).
 * VC_ERR_INPUT when a felt exponent is not a multiple of 1/2 (the firmware has no pow). */
vc_status vc_ctl_action_params(const vc_action_params *ap, double h_max_s,
                               vc_fw_action_params *out, vc_error *err);

/* The model key's virtual coupling (vc_fw.h key_m, key_k, key_c; docs/haptic.md, "The
 * key inside the step"): a model key of mass_kg at the front (< 0: VC_CTL_KEY_MASS_FRAC
 * of m_front_kg, the real key's and coil's mass at the front; 0: none, the key the
 * filter's quadratic) on a critically damped coupling of VC_CTL_KEY_OMEGA, with the
 * feed-forward VC_CTL_KEY_FF. Grand only
 * (Stein's PZM keeps the prescribed key). VC_ERR_INPUT when m_front_kg is not > 0. */
vc_status vc_ctl_action_key(vc_fw_action_params *o, double m_front_kg, double mass_kg,
                            vc_error *err);
/* The coupling's share of the real key's mass and its natural frequency (rad/s): chosen
 * by the grand's finger presses (`vcoil haptic --passivity`, docs/haptic.md): a lighter
 * or stiffer model key lets the rendered capstan rattle again, a heavier one is felt. */
#define VC_CTL_KEY_MASS_FRAC 0.4
#define VC_CTL_KEY_OMEGA 1225.0
/* The feed-forward's low-pass per update (vc_fw.h key_ff): 50 updates. Without it the
 * static deflection (1 N on 3e4 N/m: 33 um) delays the slow dip's let-off by 2.8 ms; the
 * last update's force instead (1) brings the capstan's rattle back (10 N press -13 %). */
#define VC_CTL_KEY_FF 0.02

/* The largest stable sub-step of semi-implicit Euler for the action's stiffest
 * contact, damping and friction slope at a contact force F_N (docs/haptic.md):
 * min over contacts of 2 / (c/m + sqrt(k/m)) with k = p F / d, c = 1.5 alpha F. */
double vc_ctl_action_substep(const vc_action_params *ap, double F_N);
/* The contact force the default sub-step is stable for (N): above the string and
 * capstan peaks of the shipped fast profiles (double-blow: 60 N at the string). */
#define VC_CTL_ACTION_F_MAX_N 100.0
/* The linearly implicit stepper's default step (s): chosen by accuracy against the
 * adaptive model, not by stability (docs/haptic.md, "Step and stability"): 20 steps per
 * 1 ms update, 1 ms / 20 and 0.1 % more (as Stein's below), so that the grand's worst
 * update fits 250 us on a 120 MHz M4F (docs/firmware.md; 21 steps of 47.67 us before,
 * 40 of 25 us before the backcheck's hold was critically damped). */
#define VC_CTL_ACTION_STEP_S 50.05e-6
/* Stein's PZM (one degree of freedom, softer contacts): 12 steps per 1 ms update, 1 ms / 12
 * and 0.1 % more, so that the float span of an update never asks for a 13th (its accuracy
 * against its adaptive model: docs/haptic.md). */
#define VC_CTL_ACTION_STEP_PZM_S 83.42e-6

/* A Kf over the stroke table (`vcoil fem --stroke --csv`, or a bench record): columns
 * x_m and Kf_N_per_A, or x_m, i_A and F_N (Kf = F / i); x strictly increasing. *y and
 * *k are malloc'd (caller frees). */
vc_status vc_ctl_load_kfx(const char *path, int *n, double **y, double **k, vc_error *err);
/* The Kf(x) table a design names (plant.kfx as d->files.kfx resolved it: from the
 * design's folder, or the working directory for a --set; fit kfx --update writes it)
 * into from (its path) and *y, *k (owned): *n 0 and nothing
 * allocated when the design names none. Errors say plant.kfx. */
vc_status vc_ctl_design_kfx(const vc_design *d, char *from, size_t size, int *n, double **y,
                            double **k, vc_error *err);

/* The plant's L_inc(x, i) and Kf(x, i) tables for runs of the device dev against the n
 * profiles (vc_device_l_table_plant): over the profiles' travel (the plant's positions
 * y = -x) and the drive's currents, -+drive.current_max (limits.current_peak_max where the
 * drive gives none). No L (out->L_H NULL, out->note saying why) where the plant's L is not
 * the FEM's (a given or measured plant.l, --l-analytic) or where it would be flat; no Kf
 * (out->kf_N_per_A NULL, out->kf_note saying why) where the plant's Kf is not the FEM's (a
 * given plant.kf, a measured plant.kfx table) or where it does not depend on the current;
 * out->ny 0 when neither is built. */
vc_status vc_ctl_lxi_for_profiles(vc_device *dev, const vc_profile *const *prof, int n,
                                  vc_device_lxi *out, vc_error *err);
/* The device's tables t as the transient's plant takes them (vc_tran_params.lxi, pointing
 * into t; a table t leaves out is NULL there; nx 0 when t has neither). */
void vc_ctl_lxi_tran(const vc_device_lxi *t, vc_tran_lxi *out);
/* The n profiles' travel as the plant and the FEM take it: vc_profile_travel's in
 * y = -x, lowest to highest (0, 0 for no samples). */
void vc_ctl_profiles_travel(const vc_profile *const *prof, int n, double *y_lo_m, double *y_hi_m);

#endif
