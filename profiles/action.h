/* action.h - reduced piano actions driven by an imposed key motion or a falling mass,
 * giving the force they put on the key (seed 000, 2.2; seed 001, 3.2 and 4.1-4.2):
 * the grand double escapement (action.c, data/actions/grand.ini) and Stein's
 * Prellzungenmechanik (action_pzm.c, data/actions/stein.ini). Both share the contact
 * laws, the key dynamics and the stiff integrator (action_engine.c). Every
 * parameter's value and source is in the INI files. */
#ifndef VC_PROFILES_ACTION_H
#define VC_PROFILES_ACTION_H

#include "core/error.h"
#include "profiles/profiles.h"

typedef enum { VC_ACTION_GRAND = 0, VC_ACTION_PZM = 1 } vc_action_kind;
const char *vc_action_kind_str(vc_action_kind k);

/* The Prellzungenmechanik's own parameters (action_pzm.c); its key, hammer, string
 * and integration use the shared fields of vc_action_params. */
typedef struct {
    double kapsel_arm_m;   /* key.kapsel_arm: balance pivot to the Kapsel (hammer hinge, behind) */
    double beak_arm_m;     /* hammer.beak_arm: Kapsel axis to the beak tip (behind) */
    double loop_arm_m;     /* loop.arm: Kapsel axis to the felt loop under the shank */
    double loop_k, loop_p, loop_alpha; /* loop.*: the felt loop that carries the hammer at rest */
    double gap_m;          /* pawl.gap: beak-to-lip clearance at rest */
    double overlap_m;      /* pawl.overlap: lip overhang over the beak tip at rest */
    double stop_shift_m;   /* pawl.stop_shift: regulation, + toward the hammer (more overhang) */
    double escape_arm_m;   /* pawl.escape_arm: beak travel along the lip per rad of hammer rise */
    double edge_m;         /* pawl.edge: width of the lip's rounded corner */
    double lip_k, lip_p, lip_alpha; /* pawl.lip_*: leather of the beak on the pawl */
    double lip_mu;         /* pawl.friction: beak-pawl friction coefficient */
    double spring_preload_N, spring_k; /* pawl.spring_*: the pawl's spring, at its face */
} vc_pzm_params;

/* Parameters, SI. Arms are distances from the named pivot; "front" is the key's
 * front (finger) end. One entry per INI key (section.key in the comment). The grand's
 * fields come first (a test reads them as an array of doubles). */
typedef struct {
    /* [key] */
    double key_front_arm_m;      /* key.front_arm: balance pivot to finger point */
    double key_capstan_arm_m;    /* key.capstan_arm: balance pivot to capstan (behind) */
    double key_actuator_arm_m;   /* key.actuator_arm: pivot to the coil attachment */
    double key_dip_m;            /* key.dip: front travel of a full stroke */
    double key_bottom_m;         /* key.bottom: front dip where the key-bed felt starts */
    double key_bottom_k;         /* key.bottom_stiffness: N/m^1.5 at the front */
    double key_balance_kg;       /* key.balance: the key's own front weight (leads), kg at the front */
    double key_friction_N;       /* key.friction: balance/front pin friction at the front */
    double key_inertia;          /* key.inertia: kg m^2 about the balance pivot (falling-mass touch) */
    /* [wippen] */
    double w_inertia;            /* wippen.inertia: kg m^2 about its flange */
    double w_mass_moment;        /* wippen.mass_moment: m d, kg m */
    double w_capstan_arm_m;      /* wippen.capstan_arm: flange to the capstan contact */
    double w_jack_arm_m;         /* wippen.jack_arm: flange to the jack top */
    double w_friction_Nm;        /* wippen.friction: flange friction torque */
    double cap_k, cap_p, cap_alpha; /* wippen.cushion_*: capstan felt K, exponent, HC damping s/m */
    /* [hammer] */
    double h_mass_kg;            /* hammer.mass */
    double h_inertia;            /* hammer.inertia: kg m^2 about its flange */
    double h_com_arm_m;          /* hammer.com_arm: flange to centre of mass */
    double h_strike_arm_m;       /* hammer.strike_arm: flange to the striking point */
    double h_roller_arm_m;       /* hammer.roller_arm: flange to the roller (knuckle) */
    double h_tail_arm_m;         /* hammer.tail_arm: flange to the tail (backcheck contact) */
    double h_blow_m;             /* hammer.blow: hammer-string distance at rest */
    double h_friction_Nm;        /* hammer.friction: flange friction torque */
    double rail_gap_m;           /* hammer.rail_gap: hammer rest rail below the rest position (at the head) */
    double rail_k, rail_p, rail_alpha; /* hammer.rail_*: its cushion */
    /* [jack] */
    double jack_k, jack_p, jack_alpha; /* jack.felt_*: roller felt on the jack */
    double letoff_m;             /* jack.letoff: hammer-string distance at escapement */
    double trip_m;               /* jack.trip: jack-top travel over which the jack slides out */
    double esc_friction;         /* jack.escape_friction: extra wippen load while tripping, per unit jack force */
    /* [repetition] */
    double rep_preload_N;        /* repetition.preload: spring force at the roller, lever on its stop */
    double rep_k;                /* repetition.stiffness: N/m at the roller */
    double rep_free_m;           /* repetition.free_height: lever top above the jack top, free */
    double rep_drop_m;           /* repetition.drop: hammer-string distance where the drop screw stops the lever */
    /* [string] */
    double str_k, str_p, str_alpha; /* string.*: Hunt-Crossley hammer felt on the string */
    /* [backcheck] */
    double bc_check_m;           /* backcheck.check: hammer-string distance when caught at full dip */
    double bc_gain;              /* backcheck.gain: catch-line shift per unit of key-front release */
    double bc_arm_fraction;      /* backcheck.engage: key-dip fraction from which it is in the path */
    double bc_k, bc_p, bc_alpha; /* backcheck.*: leather contact at the hammer tail */
    double bc_hold_N;            /* backcheck.hold: friction hold on a caught tail (tension limit) */
    double bc_release_m;         /* backcheck.release: key-front rise that frees a caught hammer */
    /* [damper] */
    double d_mass_kg;            /* damper.mass: equivalent mass at the key contact */
    double d_arm_m;              /* damper.arm: key pivot to the damper lift point */
    double d_engage_m;           /* damper.engage: front dip where the lift starts */
    double d_k, d_p, d_alpha;    /* damper.*: lift felt */
    /* [integration] */
    double omega_eps;            /* integration.friction_regularisation: rad/s of tanh friction */
    double rtol, atol;           /* integration.rtol / atol */
    vc_pzm_params pzm;           /* the PZM's own (kind VC_ACTION_PZM) */
    vc_action_kind kind;         /* action.kind: grand (default) or pzm */
} vc_action_params;

/* The values of data/actions/grand.ini (a test checks they agree). */
void vc_action_params_default(vc_action_params *p);
/* The values of data/actions/stein.ini (kind VC_ACTION_PZM). */
void vc_action_params_default_pzm(vc_action_params *p);
/* Overlay an INI file on *p. `[action] kind = pzm` (first in the file) starts from the
 * PZM's defaults. Unknown sections or keys, bad numbers or units are VC_ERR_INPUT
 * with the file and line. */
vc_status vc_action_load(const char *path, vc_action_params *p, vc_error *err);
/* Range checks (positive masses, let-off < blow, ...). */
vc_status vc_action_validate(const vc_action_params *p, vc_error *err);

/* Imposed key-front motion: piecewise segments, each blending the velocity from its
 * start value to v_end with a C1 smoothstep (3u^2 - 2u^3) over dur_s, so the dip,
 * velocity and acceleration are closed forms (continuous velocity and acceleration). */
#define VC_KEYMOTION_MAX_SEG 64
typedef struct {
    int n;
    double t0[VC_KEYMOTION_MAX_SEG], dur[VC_KEYMOTION_MAX_SEG];
    double x0[VC_KEYMOTION_MAX_SEG], v0[VC_KEYMOTION_MAX_SEG], v1[VC_KEYMOTION_MAX_SEG];
} vc_keymotion;

void vc_keymotion_init(vc_keymotion *k);
/* Append a segment; VC_ERR_INPUT when full or dur_s <= 0. */
vc_status vc_keymotion_add(vc_keymotion *k, double dur_s, double v_end, vc_error *err);
/* Append segments that move the front from its current dip to `dip` and stop:
 * accelerate over ramp_s to speed v (sign chosen), cruise, decelerate over stop_s. */
vc_status vc_keymotion_move_to(vc_keymotion *k, double dip, double v, double ramp_s,
                               double stop_s, vc_error *err);
double vc_keymotion_end(const vc_keymotion *k);
/* Dip (m, down-positive), velocity and acceleration at t (held after the end). */
void vc_keymotion_eval(const vc_keymotion *k, double t, double *x, double *v, double *a);

/* pressed and struck: imposed key motions (generate.c); mass: a mass set on the key
 * front and let go (seed 001 4.2.2), the key then moves under its own dynamics. */
typedef enum { VC_TOUCH_PRESSED = 0, VC_TOUCH_STRUCK = 1, VC_TOUCH_MASS = 2 } vc_touch;
const char *vc_touch_str(vc_touch t);
/* VC_ERR_USAGE for an unknown name. */
vc_status vc_touch_parse(const char *s, vc_touch *t, vc_error *err);

/* Events seen during a simulation (times in s, distances hammer-string in m). */
#define VC_ACTION_MAX_EVENTS 8
typedef struct {
    int n_trip;                   /* jack toe meets the let-off button (harsh point starts) */
    double t_trip[VC_ACTION_MAX_EVENTS];
    int n_letoff;
    double t_letoff[VC_ACTION_MAX_EVENTS], d_letoff[VC_ACTION_MAX_EVENTS];
    int n_strike;
    double t_strike[VC_ACTION_MAX_EVENTS], v_strike[VC_ACTION_MAX_EVENTS]; /* head speed at contact */
    double F_string_peak_N;
    int n_catch;
    double t_catch[VC_ACTION_MAX_EVENTS];
    double t_damper;              /* first damper lift, -1 if none */
    double d_min_m;               /* closest hammer-string distance (negative: felt compressed) */
    double t_impact;              /* string impact: peak hammer-head deceleration during the
                                     first string contact (seed 001 4.1.4), -1 if none */
    double t_keybottom;           /* key bottom: peak key deceleration on the key-bed felt during
                                     its first contact (seed 001 4.2.2), -1 if none */
    double t_escape;              /* PZM: first time the beak leaves the lip, -1 if none */
    double d_escape_m;            /* PZM: hammer-string distance then (escapement height) */
} vc_action_events;

/* Contact intervals for the time-event diagrams (seed 001 Figs. 9, 11): every
 * contact pair's on and off times. A contact still closed at the end gets the end
 * time as its off time. */
#define VC_ACTION_MAX_CONTACTS 12
#define VC_ACTION_MAX_INTERVALS 4096
typedef struct {
    int contact;     /* index into names */
    double t_on_s, t_off_s;
} vc_action_interval;
typedef struct {
    int n_contacts;
    const char *names[VC_ACTION_MAX_CONTACTS]; /* static strings */
    int n;                                     /* intervals kept */
    long dropped;                              /* intervals beyond VC_ACTION_MAX_INTERVALS */
    vc_action_interval *iv;                    /* n, owned by the result */
    double open_t[VC_ACTION_MAX_CONTACTS];     /* internal: start of an open contact, -1 */
} vc_action_contacts;

typedef struct {
    double dt_s;       /* output step; 1e-4 */
    double t_end_s;    /* 0: the end of the key motion */
    long max_steps;    /* integrator step cap; 20 000 000 */
    double mass_kg;    /* > 0: falling-mass touch, this mass set on the key front at
                          mass_t_s and left there; the key motion is then not used
                          (t_end_s must be given) */
    double mass_t_s;   /* when the mass is let go (key at rest before) */
} vc_action_sim_opts;
void vc_action_sim_opts_default(vc_action_sim_opts *o);

/* A simulation's output: the profile at the actuator plus the front view. */
typedef struct {
    vc_profile *profile;      /* t, x, v, a of the coil, F = action force at the coil */
    double *x_front_m;        /* n: key-front dip */
    double *F_front_N;        /* n: force felt at the front: action + key balance, friction, key bed */
    double *F_front_action_N; /* n: the action's share of it */
    double *hammer_dist_m;    /* n: hammer-string distance */
    double *energy_J;         /* n: kinetic + gravity + felt potentials of the action
                                 (the repetition spring's potential is not included) */
    double *v_front_m_per_s;  /* n: key-front speed (down positive) */
    double *v_hammer_m_per_s; /* n: hammer-head speed toward the string */
    vc_action_events ev;
    vc_action_contacts contacts;
    long steps;               /* integrator steps taken */
} vc_action_result;

void vc_action_result_free(vc_action_result **r);

/* Simulate from static rest under key motion km. Returns VC_ERR_NUMERIC when the
 * integrator fails or hits max_steps (message with time and step). */
vc_status vc_action_simulate(const vc_action_params *p, const vc_keymotion *km,
                             const vc_action_sim_opts *o, vc_action_result **out,
                             vc_error *err);

/* Simulate from a given initial state (tests), added to the static rest. Grand:
 * y = (theta_w, omega_w, theta_h, omega_h, z_damper, v_damper), angles from the rest
 * geometry (rad, rising); PZM: y = (theta_h, omega_h) and the rest zero. */
vc_status vc_action_simulate_from(const vc_action_params *p, const vc_keymotion *km,
                                  const double *y0, const vc_action_sim_opts *o,
                                  vc_action_result **out, vc_error *err);

/* Static down-weight and up-weight at the key front (kg): a static dip at
 * 0.01 m/s, the front force averaged over front dips [lo_m, hi_m] going down and
 * coming up, divided by g. */
vc_status vc_action_static_weights(const vc_action_params *p, double lo_m, double hi_m,
                                   double *down_kg, double *up_kg, vc_error *err);

/* Built-in profiles (profile gen). */
typedef enum {
    VC_PROFILE_STATIC_DIP = 0,
    VC_PROFILE_SOFT,
    VC_PROFILE_DOUBLE_BLOW,
    VC_PROFILE_SPRING_ESCAPEMENT,
    VC_PROFILE_CUSTOM,
    VC_PROFILE_KIND_COUNT_
} vc_profile_kind;
const char *vc_profile_kind_str(vc_profile_kind k);
/* VC_ERR_INPUT for an unknown name. */
vc_status vc_profile_kind_parse(const char *s, vc_profile_kind *k, vc_error *err);

typedef struct {
    vc_touch touch;           /* custom (pressed, struck or mass) */
    double velocity_m_per_s;  /* custom: key-front speed (for a grand's 10 mm dip; scaled
                                 to the action's dip, seed 001 4.2.2) */
    double mass_kg;           /* custom, touch mass: the falling mass; 0.4 */
    double dt_s;              /* output step; 0: 1e-4 (1e-3 for the slow kinds) */
    double spring_k_N_per_m;  /* spring-escapement: virtual spring at the coil */
    double spring_escape_m;   /* spring-escapement: coil displacement where it lets go */
} vc_gen_opts;
void vc_gen_opts_default(vc_gen_opts *o);

/* The key motion a kind uses (exposed for tests and plots). */
vc_status vc_profile_kind_motion(vc_profile_kind kind, const vc_action_params *p,
                                 const vc_gen_opts *o, vc_keymotion *km, vc_error *err);
/* Generate a kind. spring-escapement does not run the action (a virtual spring). */
vc_status vc_profile_generate(vc_profile_kind kind, const vc_action_params *p,
                              const vc_gen_opts *o, vc_action_result **out, vc_error *err);

/* The PZM's regulation study (seed 001 4.2.1): for each pawl-stop shift (added to
 * p's), the falling mass `mass_kg` on the key; the escapement height (hammer-string
 * distance when the beak last leaves the lip before the strike), the head speed at
 * the string, and whether the action works: the hammer escaped before reaching the
 * string, struck it and left it again within 5 ms. VC_ERR_INPUT for a grand. */
typedef struct {
    double shift_m;
    double d_escape_m;        /* 0 when it did not escape */
    double v_strike_m_per_s;  /* 0 when it did not strike */
    double t_escape_s;        /* relative to the impact; 0 when either is missing */
    int works;
} vc_pzm_regulation_row;
vc_status vc_action_pzm_regulation(const vc_action_params *p, double mass_kg,
                                   const double *shift_m, int n, vc_pzm_regulation_row *rows,
                                   vc_error *err);

/* The time-event table as CSV: contact,t_on_s,t_off_s,t_on_ms,t_off_ms, the last two
 * relative to the string impact (ev.t_impact; absolute times when there is none),
 * then one row per event (letoff, escape, impact, keybottom) with t_off empty. */
vc_status vc_action_events_write(const vc_action_result *r, const char *path, vc_error *err);

#endif
