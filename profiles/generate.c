/* generate.c - the built-in profiles: key motions for each kind, and the virtual spring. */
#include "profiles/action_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Touch parameters (assumed). Within the public figures (key speed up to 0.6 m/s,
 * seed 000 2.1.1): a struck touch brings the key to 60 % of its final speed within
 * 8 ms of the finger's impact and keeps accelerating to the key bed; a pressed one
 * accelerates over 70 % of the dip (seed 001 4.1.4 after Goebl et al.). The speeds
 * of soft and double-blow were calibrated so that, with the paper's actuator
 * (R 10.78 ohm, Kf 32.7 N/A, 70 g), E_j lands on Table 1 (0.036 J, 0.11 J; measured
 * 0.033 J and 0.104 J). The action model itself carries the mass of a 10 g hammer
 * through a ratio of 5.2 (about 0.25 kg at the key front), so a key-front speed of
 * 0.3 m/s already asks for 30 N at the capstan: the paper's profiles are softer
 * touches than their names suggest, or its action lighter. */
#define STRUCK_RAMP_S 0.008    /* finger-key impact to STRUCK_JUMP of the final speed */
#define STRUCK_JUMP 0.6        /* fraction of the final speed reached at the impact */
#define KEYBED_STOP_S 0.003    /* key stopping in the key-bed felt */
#define SOFT_SPEED 0.30        /* soft: struck, key-front speed at the key bed, m/s */
#define SOFT_T_END 0.20        /* soft: about 0.2 s (Table 1: E_j / P_j) */
#define DB_SPEED1 0.33         /* double blow, first strike */
#define DB_SPEED2 0.33         /* double blow, second strike after a partial release */
#define DB_T_END 0.50          /* double blow: about 0.5 s (Table 1: E_j / P_j) */
#define STATIC_SPEED 0.01      /* static dip, seed 000 3.4 */
#define GRAND_DIP_M 0.010      /* the dip these speeds are for; another action's speeds
                                  scale with its dip, keeping the timing (seed 001 4.2.2) */
#define MASS_T_RELEASE 0.005   /* falling mass: let go after 5 ms at rest */
#define MASS_T_END 0.20        /* falling mass: 0.2 s, the mass left on the key */

static const char *const kind_names[VC_PROFILE_KIND_COUNT_] = {
    "static-dip", "soft", "double-blow", "spring-escapement", "custom"};

const char *vc_profile_kind_str(vc_profile_kind k)
{
    if ((int)k < 0 || k >= VC_PROFILE_KIND_COUNT_)
        return "unknown";
    return kind_names[k];
}

vc_status vc_profile_kind_parse(const char *s, vc_profile_kind *k, vc_error *err)
{
    for (int i = 0; i < VC_PROFILE_KIND_COUNT_; i++)
        if (strcmp(s, kind_names[i]) == 0) {
            *k = (vc_profile_kind)i;
            return VC_OK;
        }
    return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                        "unknown profile kind '%s' (expected static-dip, soft, double-blow, "
                        "spring-escapement or custom)",
                        s);
}

void vc_gen_opts_default(vc_gen_opts *o)
{
    o->touch = VC_TOUCH_STRUCK;
    o->velocity_m_per_s = 0.4;
    o->mass_kg = 0.4;
    o->dt_s = 0.0;
    o->spring_k_N_per_m = 1500.0;
    o->spring_escape_m = 0.0035;
}

/* hold the key still until time t_end (no-op if already past) */
static vc_status hold_until(vc_keymotion *km, double t_end, vc_error *err)
{
    double t = vc_keymotion_end(km);
    if (t_end - t > 1e-9)
        return vc_keymotion_add(km, t_end - t, 0.0, err);
    return VC_OK;
}

static vc_status strike(vc_keymotion *km, double dip, double v, vc_touch touch, vc_error *err)
{
    double x, vv, a;
    vc_keymotion_eval(km, vc_keymotion_end(km), &x, &vv, &a);
    if (touch == VC_TOUCH_PRESSED) /* accelerate over 70 % of the travel */
        return vc_keymotion_move_to(km, dip, v, 1.4 * (dip - x) / v, KEYBED_STOP_S, err);
    /* struck: the finger's impact brings the key to STRUCK_JUMP of its final speed
     * within STRUCK_RAMP_S, then the key keeps accelerating to v at the key bed (a
     * key that kept a constant speed would let the hammer run ahead of the jack on
     * the felts' rebound, seed 001 4.2.2) */
    double v0 = STRUCK_JUMP * v;
    double d0 = 0.5 * v0 * STRUCK_RAMP_S, d2 = 0.5 * v * KEYBED_STOP_S;
    double d1 = (dip - x) - d0 - d2;
    if (d1 <= 0.0)
        return vc_keymotion_move_to(km, dip, v, STRUCK_RAMP_S, KEYBED_STOP_S, err);
    vc_status st = vc_keymotion_add(km, STRUCK_RAMP_S, v0, err);
    if (st == VC_OK)
        st = vc_keymotion_add(km, d1 / (0.5 * (v0 + v)), v, err);
    if (st == VC_OK)
        st = vc_keymotion_add(km, KEYBED_STOP_S, 0.0, err);
    return st;
}

vc_status vc_profile_kind_motion(vc_profile_kind kind, const vc_action_params *p,
                                 const vc_gen_opts *o, vc_keymotion *km, vc_error *err)
{
    vc_keymotion_init(km);
    double dip = p->key_dip_m;
    double sc = dip / GRAND_DIP_M; /* exactly 1 for the grand */
    vc_status st = VC_OK;
    switch (kind) {
    case VC_PROFILE_STATIC_DIP:
    case VC_PROFILE_SPRING_ESCAPEMENT: {
        double v = sc * (kind == VC_PROFILE_STATIC_DIP ? STATIC_SPEED : 0.02);
        int presses = kind == VC_PROFILE_STATIC_DIP ? 1 : 2;
        st = vc_keymotion_add(km, 0.1, 0.0, err);
        for (int i = 0; i < presses && st == VC_OK; i++) {
            st = vc_keymotion_move_to(km, dip, v, 0.2, 0.1, err);
            if (st == VC_OK)
                st = vc_keymotion_add(km, 0.2, 0.0, err);
            if (st == VC_OK)
                st = vc_keymotion_move_to(km, 0.0, v, 0.2, 0.1, err);
            if (st == VC_OK)
                st = vc_keymotion_add(km, 0.2, 0.0, err);
        }
        break;
    }
    case VC_PROFILE_SOFT:
        st = vc_keymotion_add(km, 0.005, 0.0, err);
        if (st == VC_OK)
            st = strike(km, dip, sc * SOFT_SPEED, VC_TOUCH_STRUCK, err);
        if (st == VC_OK)
            st = hold_until(km, SOFT_T_END, err);
        break;
    case VC_PROFILE_DOUBLE_BLOW:
        st = vc_keymotion_add(km, 0.005, 0.0, err);
        if (st == VC_OK)
            st = strike(km, dip, sc * DB_SPEED1, VC_TOUCH_STRUCK, err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.08, 0.0, err);
        /* partial release: the repetition lever re-sets the jack (seed 001 4.1.3) */
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, 0.7 * dip, sc * 0.15, 0.005, 0.005, err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.06, 0.0, err);
        if (st == VC_OK)
            st = strike(km, dip, sc * DB_SPEED2, VC_TOUCH_STRUCK, err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.15, 0.0, err);
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, 0.0, sc * 0.2, 0.005, 0.005, err);
        if (st == VC_OK)
            st = hold_until(km, DB_T_END, err);
        break;
    case VC_PROFILE_CUSTOM:
        if (o->touch == VC_TOUCH_MASS) {
            /* the key at rest; the mass moves it (vc_profile_generate) */
            if (!(o->mass_kg > 0.0) || o->mass_kg > 10.0)
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "falling mass %g kg (expected 0 to 10 kg)", o->mass_kg);
            return vc_keymotion_add(km, MASS_T_END, 0.0, err);
        }
        if (!(o->velocity_m_per_s > 0.0) || o->velocity_m_per_s > 2.0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "key velocity %g m/s (expected 0 to 2 m/s)", o->velocity_m_per_s);
        st = vc_keymotion_add(km, 0.005, 0.0, err);
        if (st == VC_OK)
            st = strike(km, dip, sc * o->velocity_m_per_s, o->touch, err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.15, 0.0, err);
        if (st == VC_OK)
            st = vc_keymotion_move_to(km, 0.0, sc * 0.1, 0.01, 0.01, err);
        if (st == VC_OK)
            st = vc_keymotion_add(km, 0.1, 0.0, err);
        break;
    default:
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "unknown profile kind %d", (int)kind);
    }
    return st;
}

/* Seed 000 3.2: a key on a virtual spring F = k x at the coil, disconnected when the
 * coil passes x_esc ("a kind of escapement") and reconnected once the key is back
 * near rest (below x_esc / 5: assumed, the paper does not say when). */
static vc_status virtual_spring(const vc_action_params *p, const vc_gen_opts *o,
                                const vc_keymotion *km, double dt, vc_action_result **out,
                                vc_error *err)
{
    *out = NULL;
    if (!(o->spring_k_N_per_m > 0.0) || !(o->spring_escape_m > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "virtual spring %g N/m escaping at %g m (both expected > 0)",
                            o->spring_k_N_per_m, o->spring_escape_m);
    double t_end = vc_keymotion_end(km);
    int n = (int)floor(t_end / dt + 1e-9) + 1;
    vc_action_result *r = NULL;
    vc_status st = act_result_new(p, n, dt, &r, err);
    if (r)
        r->ev.d_min_m = 0.0;
    if (st != VC_OK) {
        vc_action_result_free(&r);
        return st;
    }
    double ra = p->key_actuator_arm_m, Lf = p->key_front_arm_m;
    int connected = 1;
    for (int i = 0; i < n; i++) {
        double X, V, A;
        vc_keymotion_eval(km, i * dt, &X, &V, &A);
        double x = ra * X / Lf;
        if (connected && x >= o->spring_escape_m) {
            connected = 0;
            if (r->ev.n_letoff < VC_ACTION_MAX_EVENTS) {
                r->ev.t_letoff[r->ev.n_letoff] = i * dt;
                r->ev.d_letoff[r->ev.n_letoff] = 0.0;
            }
            r->ev.n_letoff++;
        } else if (!connected && x <= 0.2 * o->spring_escape_m) {
            connected = 1;
        }
        double F = connected ? o->spring_k_N_per_m * x : 0.0;
        r->profile->x_m[i] = x;
        r->profile->v_m_per_s[i] = ra * V / Lf;
        r->profile->a_m_per_s2[i] = ra * A / Lf;
        r->profile->F_N[i] = F;
        r->x_front_m[i] = X;
        r->v_front_m_per_s[i] = V;
        r->F_front_action_N[i] = F * ra / Lf;
        r->F_front_N[i] = F * ra / Lf;
    }
    *out = r;
    return VC_OK;
}

vc_status vc_profile_generate(vc_profile_kind kind, const vc_action_params *p,
                              const vc_gen_opts *o, vc_action_result **out, vc_error *err)
{
    *out = NULL;
    vc_gen_opts def;
    if (!o) {
        vc_gen_opts_default(&def);
        o = &def;
    }
    vc_keymotion km;
    vc_status st = vc_profile_kind_motion(kind, p, o, &km, err);
    if (st != VC_OK)
        return st;
    double dt = o->dt_s;
    if (!(dt > 0.0))
        dt = (kind == VC_PROFILE_STATIC_DIP || kind == VC_PROFILE_SPRING_ESCAPEMENT) ? 1e-3 : 1e-4;
    if (kind == VC_PROFILE_SPRING_ESCAPEMENT)
        return virtual_spring(p, o, &km, dt, out, err);
    vc_action_sim_opts so;
    vc_action_sim_opts_default(&so);
    so.dt_s = dt;
    if (kind == VC_PROFILE_CUSTOM && o->touch == VC_TOUCH_MASS) {
        so.mass_kg = o->mass_kg;
        so.mass_t_s = MASS_T_RELEASE;
    }
    return vc_action_simulate(p, &km, &so, out, err);
}
