/* vc_fw.h - the haptic key's firmware loop: Hall-pair position, velocity and
 * acceleration filter, force target and feed-forward voltage law, as a PWM command.
 *
 * Self-contained: this header and vc_fw.c compile on a microcontroller with no other
 * vcoil file and no libc (not even math.h: every transcendental is precomputed into
 * the parameters by the host, see `vcoil firmware`). Fixed-size state, no allocation,
 * no globals. The scalar type is VC_FW_REAL (double unless defined before inclusion).
 *
 * The chain, each step with its source (seed 000 = Timmermans et al.):
 *   1. Hall pair (eq. 2): U = k (U_front^2 - U_rear^2), x = x0 + gain U, from the two
 *      ADC readings in counts (U_s = lsb (count + 1/2)).
 *   2. velocity and acceleration of x (2.3, 3.3): the sliding linear-regression
 *      filter (least-squares line or parabola over the last `window` samples,
 *      evaluated at the newest one; weights precomputed, vc_fw_lr_weights), or the
 *      constant-acceleration Kalman filter (the paper's suggested improvement, its
 *      ref. [27]; Bar-Shalom, Li & Kirubarajan 2001, 6.2.3).
 *   3. force target (eq. 8): F_act = F_mod - m (a + g), F_mod from a callback (a
 *      real-time action model, or a profile replay).
 *   4. feed-forward law (eq. 9): V_ref = R i_ref + L di_ref/dt - Kf v, i_ref = F_act/Kf
 *      clamped to the drive's current. The paper's + Kf x' has x along the force; here
 *      x grows with the press and F_act opposes it, so the back-EMF is -Kf v (resisting
 *      the press the coil brakes: V and i of opposite signs, paper 2.6). Two
 *      discretisations over the update period T:
 *      VC_FW_LAW_EQ9 takes di_ref/dt = (i_ref - i_prev)/T (the paper's law as printed);
 *      VC_FW_LAW_ZOH inverts the exact RL step of a voltage held for T:
 *      V = -Kf v + R (i_ref - E i_prev) / (1 - E), E = exp(-T R / L), which drives the
 *      model coil from i_prev to i_ref exactly in one period, and tends to eq. 9 when
 *      T << L/R (expand E = 1 - T R/L).
 *      With a Kf(x) table (kfx_n >= 2), Kf is taken at the filtered position.
 *   5. PWM command u = V_ref / V_supply (bipolar H-bridge, duty (1 + u)/2), with an
 *      optional dead-time compensation u += sign(i_ref) 2 t_dead f_pwm, saturated to
 *      [-1, 1]. */
#ifndef VC_FW_H
#define VC_FW_H

#ifndef VC_FW_REAL
#define VC_FW_REAL double
#endif
typedef VC_FW_REAL vc_fw_real;

#define VC_FW_MAX_WINDOW 255
#define VC_FW_MAX_KFX 64

typedef enum { VC_FW_FILTER_LR = 0, VC_FW_FILTER_KALMAN = 1 } vc_fw_filter;
typedef enum { VC_FW_LAW_ZOH = 0, VC_FW_LAW_EQ9 = 1 } vc_fw_law;

/* Everything the loop needs, SI. `vcoil firmware` writes it as actuator_params.h. */
typedef struct {
    /* coil model the controller believes (design or bench fit) */
    vc_fw_real kf_N_per_A, r_ohm, l_H, mass_kg, g_m_per_s2;
    /* drive */
    vc_fw_real supply_V, current_max_A;
    vc_fw_real dead_comp;        /* 2 t_dead f_pwm: dead-time compensation of u; 0: off */
    /* rates */
    vc_fw_real sample_period_s;  /* sensor sampling step h */
    vc_fw_real update_period_s;  /* control update step T */
    /* Hall pair and ADC (eq. 2) */
    vc_fw_real adc_lsb_V;        /* volts per count */
    vc_fw_real hall_k_per_V;     /* k of eq. 2 (1/V: U has volts) */
    vc_fw_real hall_x0_m, hall_gain_m_per_V; /* x = x0 + gain U */
    /* filter */
    int filter;                  /* vc_fw_filter */
    int window;                  /* regression samples, 3..VC_FW_MAX_WINDOW */
    vc_fw_real lr_wx[VC_FW_MAX_WINDOW], lr_wv[VC_FW_MAX_WINDOW], lr_wa[VC_FW_MAX_WINDOW];
                                 /* weights, oldest sample first: x = sum w y, v in 1/s, a in 1/s2 */
    vc_fw_real kal_F[3][3], kal_Q[3][3], kal_r_m2; /* Kalman transition, process noise, R */
    /* law */
    int law;                     /* vc_fw_law */
    vc_fw_real zoh_E;            /* exp(-T R / L) */
    /* Kf over the stroke (compensation): kfx_N_per_A[j] at y = kfx_y0_m + j kfx_dy_m, the
     * coil displacement along +y (a press moves it to y = -x), j < kfx_n <=
     * VC_FW_MAX_KFX, linear between the points and held beyond; kfx_n < 2: the
     * constant kf_N_per_A. i_ref and the back-EMF then use Kf at the filtered x. */
    int kfx_n;
    vc_fw_real kfx_y0_m, kfx_dy_m;
    vc_fw_real kfx_N_per_A[VC_FW_MAX_KFX];
    /* time-domain passivity observer and controller on the rendered port (Hannaford &
     * Ryu, IEEE Trans. Robot. Autom. 18 (2002) 1): the largest damping the controller
     * adds, N s/m at the coil; 0: off (the loop as without it, bit for bit) */
    vc_fw_real po_damping_max_N_s_per_m;
} vc_fw_params;

/* What one update computed (for logs and tests). */
typedef struct {
    vc_fw_real t_s, x_m, v_m_per_s, a_m_per_s2; /* filtered kinematics */
    vc_fw_real F_mod_N, F_act_N, i_ref_A;
    vc_fw_real V_ref_V;          /* demanded voltage, before saturation */
    vc_fw_real u;                /* PWM command in [-1, 1] */
    int saturated;               /* 1 when |u| was clipped */
} vc_fw_out;

/* The loop's state. Plain struct (static placement); only vc_fw_* touch it. */
typedef struct {
    vc_fw_params p;
    int count;                   /* samples seen (saturates at window) */
    int head;                    /* ring index of the next write */
    vc_fw_real buf[VC_FW_MAX_WINDOW];
    vc_fw_real kx[3], kP[3][3];  /* Kalman state and covariance */
    vc_fw_real x_last;           /* newest position sample */
    vc_fw_real i_prev;           /* model current: the previous i_ref */
    int have_prev;
    vc_fw_out last;
    vc_fw_real po_E_J;           /* passivity observer: the work the key did on the device */
    vc_fw_real po_x, po_F, po_F0; /* the previous update's position and rendered force, and
                                    the force of the update before */
    int po_have;
} vc_fw;

/* F_mod from the key kinematics (filtered); user last. */
typedef vc_fw_real (*vc_fw_fmod_fn)(vc_fw_real t_s, vc_fw_real x_m, vc_fw_real v_m_per_s,
                                    vc_fw_real a_m_per_s2, void *user);

/* Regression weights for a causal fit of degree 1 or 2 over `window` samples of step
 * h, oldest first. Returns 0, or -1 for a bad window or degree. */
int vc_fw_lr_weights(int window, int degree, vc_fw_real h_s, vc_fw_real *wx, vc_fw_real *wv,
                     vc_fw_real *wa);
/* Kalman matrices for step h and white-jerk density q (m2/s5). */
void vc_fw_kalman_matrices(vc_fw_real h_s, vc_fw_real q, vc_fw_real F[3][3], vc_fw_real Q[3][3]);

/* Start the loop (copies p). */
void vc_fw_init(vc_fw *s, const vc_fw_params *p);
/* Position from the two Hall ADC counts (eq. 2). */
vc_fw_real vc_fw_hall_position(const vc_fw_params *p, int count_front, int count_rear);
/* One sensor sample (call at the sampling rate). Returns the position. */
vc_fw_real vc_fw_sample(vc_fw *s, int count_front, int count_rear);
/* Same from a position already computed (tests, other sensors). */
void vc_fw_sample_position(vc_fw *s, vc_fw_real x_m);
/* The filter's current estimate (x, v, a). */
void vc_fw_kinematics(const vc_fw *s, vc_fw_real *x, vc_fw_real *v, vc_fw_real *a);
/* One control update at time t (call at the update rate): returns the PWM command u
 * in [-1, 1]; out (may be NULL) gets the details. */
vc_fw_real vc_fw_update(vc_fw *s, vc_fw_real t_s, vc_fw_fmod_fn fmod, void *user, vc_fw_out *out);

/* ---- the real-time action model (seed 000, 2.2.1 and 3.3: F_mod computed in the loop)
 *
 * The reduced grand action of profiles/action.c (wippen, hammer, damper; felt contacts
 * F = K d^p (1 + 1.5 alpha d'), escapement, repetition lever, backcheck), advanced by
 * fixed steps of a linearly implicit scheme: the stiff forces (the contacts' elastic and
 * damping parts, the regularised flange friction) linearised about the step's start
 * with their analytic Jacobian, the elastic part by the trapezoidal rule and the damping
 * backward, so each step is one 2x2 solve and one scalar division, with no iteration
 * (Baraff & Witkin, SIGGRAPH 1998; a W-method, Hairer & Wanner, Solving ODEs II, IV.7).
 * On the linear contact m x'' + c x' + k x = 0 it is passive for every h > 0: the
 * modified energy m v^2/2 + k x^2/2 + c h v^2/4 falls by c h ((v0 + v1)/2)^2 per step
 * (docs/haptic.md, "Stepper"). Key motion over an update interval: the quadratic through
 * the newest filtered sample, X(t) = X_k + V_k (t - t_k) + A_k (t - t_k)^2 / 2, taken at
 * each step's middle for the forces and at its end for the output. The default step is
 * 50.05 us (20 per 1 ms update, chosen by accuracy and the M4F's 250 us budget:
 * VC_CTL_ACTION_STEP_S, docs/haptic.md "Stepper"); implicit = 0
 * gives the semi-implicit Euler of before, stable only below ~5.7 us.
 * Freestanding: no libm. Felt exponents must be multiples of 1/2 (d^p = d^n sqrt(d),
 * sqrt by Newton iteration; in float from the exponent bits and two Newton steps);
 * tanh through exp by Cody & Waite's reduction and a fixed polynomial; cos/sin of the
 * hammer angle by Taylor series in Horner form (|phi| < 1 rad). Fixed-size state, no allocation. */

#define VC_FW_ACT_MAX_SUB 1024
#define VC_FW_ACT_MAX_EVENTS 8

typedef struct {
    /* key levers (front arm L_f, capstan arm, actuator arm), front travel */
    vc_fw_real Lf, r_cap, r_act, dip;
    /* wippen */
    vc_fw_real w_I, w_md, w_rc, w_rj, w_Tf;
    /* hammer */
    vc_fw_real h_m, h_I, h_rcom, h_Ls, h_rr, h_rt, h_blow, h_Tf, rail_gap;
    /* jack */
    vc_fw_real letoff, trip, esc_friction;
    /* repetition */
    vc_fw_real rep_preload, rep_k, rep_free, rep_drop;
    /* backcheck */
    vc_fw_real bc_check, bc_gain, bc_engage_frac, bc_hold, bc_release;
    /* damper */
    vc_fw_real d_m, d_arm, d_engage;
    /* contacts: K, 2p (an integer: p a multiple of 1/2), alpha, in the order of
     * VC_FW_C_* below */
    vc_fw_real cK[6], calpha[6];
    int cp2[6];
    vc_fw_real omega_eps, g;
    vc_fw_real h_max_s;          /* largest sub-step */
    int implicit;                /* 1: linearly implicit Euler (the contacts' and the
                                    friction's Jacobian in the step); 0: semi-implicit
                                    Euler (stable only below the explicit bound) */
    int kind;                    /* VC_FW_ACTION_GRAND (0) or VC_FW_ACTION_PZM */
    /* Stein's Prellzungenmechanik (kind PZM; profiles/action_pzm.c's model): the Kapsel's
     * arm behind the balance pivot, the beak's and the felt loop's arms about the Kapsel,
     * the pawl's gap, overhang (overlap + stop shift), the beak's travel along the lip per
     * radian, the lip's corner, beak-pawl friction, the pawl spring's preload and
     * stiffness. Its contacts use cK/calpha/cp2 at VC_FW_P_LIP, VC_FW_P_LOOP and
     * VC_FW_C_STRING; of the grand's fields it uses Lf, r_act, dip, h_m, h_I, h_rcom,
     * h_Ls, h_blow, h_Tf (the Kapsel's friction), omega_eps, g, h_max_s, implicit. */
    vc_fw_real pz_rk, pz_rb, pz_rl, pz_gap, pz_overhang, pz_ce, pz_edge, pz_mu;
    vc_fw_real pz_preload, pz_k;
    /* The model's key (kind GRAND): 0 (key_m = 0), the key is the filter's quadratic X(t),
     * a prescribed motion; key_m > 0, a virtual coupling (Colgate, Stanley & Brown, 1995):
     * a model key of mass key_m (kg, at the front) at X(t) + e, tied to X(t) by a spring
     * key_k (N/m) and damper key_c (N s/m), its deviation e a fourth unknown of the step's
     * implicit solve, key_m (A + e'') = -F_front - key_k e - key_c e' + F_ff, and the
     * force rendered the coupling's less the model key's mass times the quadratic's A,
     * F_ff - key_k e - key_c e' - key_m A = F_front + key_m e''. F_ff, the rendered force
     * low-passed by key_ff per update, takes the coupling's static deflection F / key_k
     * out (docs/haptic.md, "The key inside the step"). vc_fw_action_advance only (one
     * vc_fw_action_step is the prescribed key's); implicit = 1 only. */
    vc_fw_real key_m, key_k, key_c, key_ff;
} vc_fw_action_params;

enum { VC_FW_C_CAP = 0, VC_FW_C_JACK, VC_FW_C_RAIL, VC_FW_C_STRING, VC_FW_C_BC, VC_FW_C_DAMPER };
enum { VC_FW_ACTION_GRAND = 0, VC_FW_ACTION_PZM = 1 };
enum { VC_FW_P_LIP = 0, VC_FW_P_LOOP = 1 }; /* the PZM's contacts in cK/calpha/cp2 */

/* Events of the rendered action (times in s; distances hammer-string in m). */
typedef struct {
    int n_trip, n_letoff, n_strike, n_catch;
    vc_fw_real t_trip[VC_FW_ACT_MAX_EVENTS], t_letoff[VC_FW_ACT_MAX_EVENTS];
    vc_fw_real d_letoff[VC_FW_ACT_MAX_EVENTS], v_letoff[VC_FW_ACT_MAX_EVENTS];
    vc_fw_real t_strike[VC_FW_ACT_MAX_EVENTS], v_strike[VC_FW_ACT_MAX_EVENTS];
    vc_fw_real t_catch[VC_FW_ACT_MAX_EVENTS];
    vc_fw_real t_damper;         /* first damper lift, -1 if none */
} vc_fw_action_events;

typedef struct {
    vc_fw_action_params p;
    vc_fw_real y[6];             /* theta_w, omega_w, theta_h, omega_h, z_d, v_d */
    vc_fw_real th_w0, th_h0, z_d0, th_hs, y_lo, y_ds; /* rest and stop geometry */
    vc_fw_real rc, rd, rt, itrip, ieps, phi0; /* r_cap/Lf, d_arm/Lf, h_rt/Ls, 1/trip,
                                                 1/omega_eps, -blow/Ls */
    int jack_out, releasing, toe_on, bc_armed, bc_caught, in_string;
    vc_fw_real bc_X, bc_hold_c;  /* dip where the tail was caught; the hold's damping */
    vc_fw_real c_a15[6], c_pk[6], c_a15k[6]; /* per contact: 1.5 alpha, p K, 1.5 alpha K */
    int c_n[6];                  /* per contact: the integer power of d^(p-1), p2 / 2 - 1 */
    vc_fw_real g_w, g_h, g_d, g_dlift; /* w_md g, h_m g h_rcom, d_m g, 0.05 d_m g */
    vc_fw_real wh_prev;          /* hammer rate at the previous step (the catch) */
    vc_fw_real pz_c0;            /* PZM: the felt loop's compression at rest */
    int pz_front, pz_lip_on;     /* PZM: beak past the lip's corner (on the pawl's face);
                                    the beak pressed the lip at the last step */
    vc_fw_real t;                /* time of the state */
    int started;
    vc_fw_real X, V;             /* key-front dip and speed of the last sub-step */
    vc_fw_real F_front;          /* the action's force at the key front, last sub-step */
    long substeps;               /* sub-steps taken (cost accounting) */
    vc_fw_action_events ev;
    vc_fw_real lead_s;           /* advance the action this far past each sample along the
                                    filter's quadratic (delay compensation; 0: causal) */
    vc_fw_real key_e, key_ve, key_mA, key_ff; /* key_m > 0: the model key's deviation from the
                                    quadratic and its rate; key_m A - key_ff over the
                                    update; the feed-forward force */
} vc_fw_action;

/* Solve the static rest (bisection, capped) and start at t = 0 with the key at rest.
 * Returns 0, or -1 when the rest is not bracketed or a parameter is out of range. */
int vc_fw_action_init(vc_fw_action *s, const vc_fw_action_params *p);
/* One sub-step of length h with the key front at dip X, speed V at its end: returns
 * the action's force at the key front (N, resisting the press). */
vc_fw_real vc_fw_action_step(vc_fw_action *s, vc_fw_real h, vc_fw_real X, vc_fw_real V);
/* Advance to time t with the key-front kinematics X, V, A measured at t (sub-steps of
 * at most h_max_s, at most VC_FW_ACT_MAX_SUB); returns the force at the key front. */
vc_fw_real vc_fw_action_advance(vc_fw_action *s, vc_fw_real t_s, vc_fw_real X, vc_fw_real V,
                                vc_fw_real A);
/* The F_mod callback of vc_fw_update (user: a vc_fw_action): the coil's kinematics
 * (x = r_act X / L_f) to the key front, advance, and the force back at the coil. */
vc_fw_real vc_fw_action_fmod(vc_fw_real t_s, vc_fw_real x_m, vc_fw_real v_m_per_s,
                             vc_fw_real a_m_per_s2, void *user);
/* Hammer-string distance of the current state (m). */
vc_fw_real vc_fw_action_hammer_distance(const vc_fw_action *s);

#endif
