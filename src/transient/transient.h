/* transient.h - the transient check of seed 000, 2.6 and 3.2: the coil circuit driven by
 * an H-bridge under the firmware loop (firmware/vc_fw.h), against a profile's motion and
 * force, with sensors, thermal model and the checks of a design's [limits].
 *
 * Plant (eqs. 4-5): L di/dt = V - R(T) i - Kf w, F = Kf i, with w the coil's velocity
 * along its force. A profile's x and v are positive with the press and its F opposes
 * the press (profiles.h), so w = -v: the back-EMF is -Kf v, and V i = R i^2 + (L i^2/2)'
 * + F w is the energy balance with F w the actuator's mechanical power (negative while
 * it resists the press: the braking mode of paper 2.6, where V and i have opposite
 * signs). The key's motion is imposed by the finger, so the circuit does not feed back
 * on it. Between PWM edges V is constant and w linear in t (the profile's samples,
 * linearly interpolated), so every step is the closed form
 *     i(t) = alpha + beta (t - tau) + (i0 - alpha + beta tau) exp(-t / tau),
 *     tau = L / R, alpha = (V - Kf w0) / R, beta = -Kf dw/dt / R,
 * exact whatever the step; the integrals of i, i^2 and t i over the step are taken in
 * closed form too, so the energy balance  int V i = int R i^2 + int Kf w i + [L i^2/2]
 * holds to round-off (int Kf w i is E_mech below). Steps are split at PWM edges, at
 * profile samples and (switch-resolved) at every switching and dead-time edge.
 *
 * H-bridge: bipolar PWM, duty D = (1 + u)/2, V = +Vs for the first D T of each period and
 * -Vs after. During the dead time t_d after each edge both switches are off and the
 * free-wheeling diodes apply -sign(i) Vs: for i > 0 the positive pulse starts t_d
 * late, for i < 0 it ends t_d late (the current's sign at the start of the period
 * decides; no dead time when D is 0 or 1). VC_TRAN_AVERAGED holds the period's mean
 * of that waveform; VC_TRAN_SWITCHED resolves it, and then the delivered force at a
 * sample is the mean over its PWM period (the samples fall on the ripple's trough).
 *
 * Sensors: a Hall pair in opposition about hall_center (U_front = Vfs (1/2 + s),
 * U_rear = Vfs (1/2 - s), s = (x - x_c) / range, so U_front^2 - U_rear^2 is linear in
 * x as eq. 2 states), each with Gaussian noise of sqrt(2) noise_m in position (the pair
 * averages it to noise_m) and an ADC of adc_bits over [0, Vfs]; sampled at
 * sample_rate. Noise from a seeded splitmix64 generator (Steele, Lea & Flood,
 * OOPSLA 2014) through Box-Muller: runs are reproducible.
 *
 * Control: vc_fw_update at update_rate, from the samples up to its time; its command
 * takes effect at the first PWM period that starts at least `delay` later. At t0 the
 * loop is taken as settled: the first command holds from t0 and the current starts at
 * that command's steady state.
 *
 * Thermal: one lump, C dT/dt = R i^2 - (T - T_amb) / R_th (exact step with the step's
 * mean Joule power), R(T) = R_ref (1 + alpha (T - T_ref)) (IEC 60028). */
#ifndef VC_TRANSIENT_H
#define VC_TRANSIENT_H

#include <stdio.h>

#include "firmware/vc_fw.h"
#include "core/error.h"
#include "profiles/profiles.h"

typedef enum { VC_TRAN_AVERAGED = 0, VC_TRAN_SWITCHED = 1 } vc_tran_pwm;
const char *vc_tran_pwm_str(vc_tran_pwm m);

/* The plant's large-signal tables over position and current (docs/transient.md, "L over
 * position and current"), on one grid: the displacements y_m[j] along +y (as the kfx table
 * below: a press moves the coil to y = -x) and the currents i_A[m], both strictly
 * increasing, entry [j * ni + m], bilinear between points and held beyond the ends (ni = 1:
 * over x only). The caller owns the arrays.
 * - L_H: the incremental inductance L_inc(x, i) = dpsi/di (NULL: l_H throughout), so that
 *   V = R i + L_inc(x, i) di/dt + Kf w. Each step holds L at its mid position and its start
 *   current (a step is at most a PWM period or a profile sample), so the energy balance
 *   stays exact with dE_mag the sum of the steps' L (i1^2 - i0^2) / 2, which for a table
 *   tends to int i L_inc(x, i) di, the field energy of the flux linkage's path.
 * - kf_N_per_A: Kf(x, i) = F(x, i) / i, the magnets' Kf at i = 0 (NULL: the kfx table or
 *   kf_N_per_A; given, it outranks both). Held like L over a step, for the force and the
 *   back-EMF alike, so int V i = int R i^2 + int Kf w i + dE_mag still holds to round-off.
 *   With the current's columns all equal it gives the kfx table's Kf(x) bit for bit. */
typedef struct {
    int nx, ni;
    const double *y_m, *i_A;
    const double *L_H;
    const double *kf_N_per_A;
} vc_tran_lxi;

/* The real actuator, drive, sensors and timing (the controller's beliefs are the
 * vc_fw_params). SI. */
typedef struct {
    double r_ref_ohm, t_ref_K, alpha_per_K;   /* R(T) = r_ref (1 + alpha (T - t_ref)) */
    double l_H, kf_N_per_A, mass_kg, g_m_per_s2;
    double supply_V, pwm_frequency_Hz, dead_time_s;
    vc_tran_pwm pwm;
    double r_th_K_per_W, c_th_J_per_K, ambient_K;
    double sample_rate_Hz, noise_m, range_m, adc_fullscale_V, hall_center_m;
    int adc_bits;                             /* 0: ideal sensor, no quantisation */
    unsigned long long seed;
    double update_rate_Hz, delay_s;
    double turns, bundle_area_m2;             /* j = N i / (h_b l_b) (Fig. 14) */
    int record_trace;                         /* keep the loop's inputs and outputs */
    /* The plant's Kf over the stroke (0 points: kf_N_per_A throughout): kfx_N_per_A[j]
     * at the coil displacement kfx_y_m[j] along +y (as `vcoil fem --stroke` and `fit
     * kfx` tables give it; a press moves the coil down, y = -x), strictly increasing,
     * interpolated linearly and held beyond the ends. The caller owns the arrays. */
    int kfx_n;
    const double *kfx_y_m, *kfx_N_per_A;
    /* The plant's tables over position and current (lxi.nx 0: none; vc_tran_lxi). */
    vc_tran_lxi lxi;
    /* The magnets' temperature on every Kf of the plant (kf_N_per_A, the kfx and lxi
     * tables): the factor Kf(T_m) / Kf at the temperature they were made at (0 or 1: none;
     * thermal.magnet_coupling, vc_ctl_magnet_kf_factor, docs/transient.md). */
    double kf_magnet_factor;
} vc_tran_params;

/* 20 kHz averaged PWM, 23 kHz 12-bit ideal-noise-free sensors... : every field set to a
 * harmless default; callers fill the actuator. */
void vc_tran_params_default(vc_tran_params *p);

/* The firmware loop's inputs and outputs in call order, to replay it elsewhere
 * (tests/firmware). kind: 0 ADC sample (a, b = counts), 1 position sample (x), 2
 * update at t with F_mod = the callback's answer and u = the command returned. */
typedef struct {
    int kind;
    int a, b;
    double x, t, F_mod, u;
} vc_tran_event;

/* Limits of the checks; 0 = none. */
typedef struct {
    double voltage_peak_V, current_peak_A, j_peak_A_per_m2, j_rms_A_per_m2;
    double temperature_rise_K, force_rms_error_N, force_peak_error_N, latency_s;
} vc_tran_limits;

enum { VC_TRAN_MAX_CHECKS = 8 };

typedef struct {
    /* series on the profile's samples (n); F_mod is the profile's force, F_target
     * = F_mod - m (a + g) (eq. 8); the voltage terms are means over [t_k, t_k+1]
     * (the last repeats), and V = Ri + L di/dt + V_emf holds exactly, V_emf = -Kf v */
    int n;
    double *t_s, *i_A, *F_mod_N, *F_target_N, *F_del_N, *j_A_per_m2, *T_K;
    double *V_V, *V_R_V, *V_L_V, *V_emf_V;
    /* figures */
    double duration_s;
    double V_peak_V;          /* largest |V_ref| the loop demanded (before saturation) */
    double V_applied_peak_V;  /* largest |mean bridge voltage| over a PWM period */
    double i_peak_A, j_peak_A_per_m2, j_rms_A_per_m2;
    double E_j_J, P_j_mean_W, T_rise_K, T_rise_steady_K;
    double force_rms_error_N, force_peak_error_N, t_force_peak_error_s;
    double latency_s;         /* delay + the wait for the PWM period: worst case */
    int n_updates, n_saturated, n_samples, n_adc_clipped;
    /* energy balance (J): E_in = E_joule + E_mech + dE_mag to round-off; E_mech = int F w
     * is the work the actuator does on the key (negative: it brakes the press) */
    double E_in_J, E_joule_J, E_mech_J, dE_mag_J;
    /* checks */
    int pass, n_failed;
    const char *failed[VC_TRAN_MAX_CHECKS];
    /* replay trace (record_trace) */
    int n_events;
    vc_tran_event *events;
} vc_tran_result;

void vc_tran_result_free(vc_tran_result **r);

/* Run the loop `fw` on plant `p` against profile `prof` (F, x, v, a). VC_ERR_INPUT for
 * inconsistent parameters (non-positive L, rates, a delay beyond the command queue). */
vc_status vc_tran_run(const vc_tran_params *p, const vc_fw_params *fw, const vc_profile *prof,
                      vc_tran_result **out, vc_error *err);

/* Fill pass / failed against the limits (names: voltage_peak, current_peak, j_peak,
 * j_rms, temperature_rise, force_rms_error, force_peak_error, latency). */
void vc_tran_check(vc_tran_result *r, const vc_tran_limits *lim);

/* Write the trace as text, one event a line: `S front rear` (ADC counts), `P x` or
 * `U t F_mod u` (hex floats, %a, so the replay is bit-exact); `#` lines are comments. */
vc_status vc_tran_trace_write(FILE *fp, const vc_tran_result *r);

/* The plant's Kf at position x (the coil's displacement in the press direction): the
 * kfx table (along +y = -x, linear between points, held beyond its ends) when it has two
 * or more points, else kf_N_per_A; times kf_magnet_factor. */
double vc_tran_plant_kf(const vc_tran_params *p, double x_m);

/* The plant's Kf at position x and current i: the lxi table's Kf(x, i) (bilinear, held
 * beyond its ends) when it has one, else vc_tran_plant_kf. */
double vc_tran_plant_kf_i(const vc_tran_params *p, double x_m, double i_A);

/* The plant's incremental L at position x (press direction, as vc_tran_plant_kf) and
 * current i: the lxi table's L (bilinear, held beyond its ends) when it has one, else
 * l_H. */
double vc_tran_plant_l(const vc_tran_params *p, double x_m, double i_A);

/* One exact RL step of length h with constant V and w = v0 + s t, the velocity along
 * the force (closed form above);
 * returns i(h) and, when ints is not NULL, {int i, int i^2, int t i} over [0, h]. */
double vc_tran_rl_step(double i0, double h, double V, double R, double L, double kf,
                       double v0, double s, double ints[3]);

/* The trace (vc_tran_trace_write) into path as an atomic file, design its input. */
vc_status vc_tran_trace_file(const char *path, const vc_tran_result *r, const char *design,
                             vc_error *err);
/* Every step as CSV: t, i, the voltage terms (means over [t_k, t_k+1]), the forces and
 * their error, j and T. */
vc_status vc_tran_write_csv(const char *path, const vc_tran_result *r, vc_error *err);
/* PREFIX_voltage.png, PREFIX_force.png, PREFIX_j.png (paper Figs. 12-14), title first. */
vc_status vc_tran_write_plots(const char *prefix, const vc_tran_result *r, const char *title,
                              vc_error *err);

/* Wall time of vc_fw_update on this machine: the recorded trace (r's events) replayed
 * `reps` times through a fresh loop. worst_s: the largest over updates of each update's
 * fastest replay (a preemption of the host process, which a microcontroller does not
 * have, does not count as computation); worst_raw_s the raw worst; mean_s over the same
 * fastest replays; sample_mean_s a sample's mean. All 0 when out of memory. */
typedef struct {
    double worst_s, worst_raw_s, mean_s, sample_mean_s;
} vc_tran_timing;
void vc_tran_time_loop(const vc_fw_params *fwp, const vc_tran_result *r, int reps, vc_tran_timing *tm);

#endif
