/* control_action.c - the firmware action model's parameters from profiles' action
 * (the host side of firmware/vc_fw.h vc_fw_action; method in docs/haptic.md). */
#include <math.h>
#include <string.h>

#include "control/control.h"

/* 2p as an integer, or -1 when p is not a multiple of 1/2 in [1, 4]. */
static int half_exponent(double p)
{
    double p2 = 2.0 * p;
    long n = lround(p2);
    if (fabs(p2 - (double)n) > 1e-12 || n < 2 || n > 8)
        return -1;
    return (int)n;
}

/* Semi-implicit Euler on m x'' + c x' + k x = 0 is stable for h < 2/(c/m + sqrt(k/m))
 * (a sufficient form of h^2 k/m + 2 h c/m < 4, the amplification-matrix bound;
 * Hairer & Wanner, Solving ODEs II, IV.2). */
static double contact_bound(double K, double p, double alpha, double m, double F)
{
    double d = pow(F / K, 1.0 / p);
    double k = p * F / d, c = 1.5 * alpha * F;
    return 2.0 / (c / m + sqrt(k / m));
}

/* The PZM's: its lip, loop and string on the hammer about the Kapsel, and the
 * Kapsel's friction (the same bounds as the grand's). */
static double pzm_substep(const vc_action_params *ap, double F_N)
{
    const vc_pzm_params *q = &ap->pzm;
    double I = ap->h_inertia;
    double m_b = I / (q->beak_arm_m * q->beak_arm_m), m_l = I / (q->loop_arm_m * q->loop_arm_m);
    double h = contact_bound(q->lip_k, q->lip_p, q->lip_alpha, m_b, F_N);
    h = fmin(h, contact_bound(q->loop_k, q->loop_p, q->loop_alpha, m_l, F_N));
    h = fmin(h, contact_bound(ap->str_k, ap->str_p, ap->str_alpha,
                              I / (ap->h_strike_arm_m * ap->h_strike_arm_m), F_N));
    return fmin(h, 2.0 * I * ap->omega_eps / ap->h_friction_Nm);
}

double vc_ctl_action_substep(const vc_action_params *ap, double F_N)
{
    if (ap->kind == VC_ACTION_PZM)
        return pzm_substep(ap, F_N);
    double m_wc = ap->w_inertia / (ap->w_capstan_arm_m * ap->w_capstan_arm_m);
    double m_wj = ap->w_inertia / (ap->w_jack_arm_m * ap->w_jack_arm_m);
    double m_hr = ap->h_inertia / (ap->h_roller_arm_m * ap->h_roller_arm_m);
    double m_hs = ap->h_inertia / (ap->h_strike_arm_m * ap->h_strike_arm_m);
    double m_ht = ap->h_inertia / (ap->h_tail_arm_m * ap->h_tail_arm_m);
    double m_j = m_wj * m_hr / (m_wj + m_hr);
    double h = contact_bound(ap->cap_k, ap->cap_p, ap->cap_alpha, m_wc, F_N);
    h = fmin(h, contact_bound(ap->jack_k, ap->jack_p, ap->jack_alpha, m_j, F_N));
    h = fmin(h, contact_bound(ap->str_k, ap->str_p, ap->str_alpha, m_hs, F_N));
    h = fmin(h, contact_bound(ap->rail_k, ap->rail_p, ap->rail_alpha, m_hs, F_N));
    h = fmin(h, contact_bound(ap->bc_k, ap->bc_p, ap->bc_alpha, m_ht, F_N));
    h = fmin(h, contact_bound(ap->d_k, ap->d_p, ap->d_alpha, ap->d_mass_kg, F_N));
    /* regularised Coulomb friction T tanh(w / eps): slope T / eps, a damper of
     * I / (slope) time constant; explicit stability h < 2 I eps / T */
    h = fmin(h, 2.0 * ap->w_inertia * ap->omega_eps / ap->w_friction_Nm);
    h = fmin(h, 2.0 * ap->h_inertia * ap->omega_eps / ap->h_friction_Nm);
    return h;
}

/* The shared tail: gravity, the step, the scheme. */
static vc_status finish(const vc_action_params *ap, double h_max_s, vc_fw_action_params *o,
                        vc_error *err)
{
    o->g = VC_GRAVITY_M_PER_S2;
    o->h_max_s = h_max_s > 0.0 ? h_max_s
                 : ap->kind == VC_ACTION_PZM ? VC_CTL_ACTION_STEP_PZM_S : VC_CTL_ACTION_STEP_S;
    o->implicit = 1;
    if (!(o->h_max_s > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "action sub-step %g s", o->h_max_s);
    return VC_OK;
}

/* Stein's PZM (action_pzm.c): its contacts in the lip, loop and string slots, the rest
 * of the contact table unused (a soft placeholder the stepper never evaluates). */
static vc_status pzm_params(const vc_action_params *ap, double h_max_s, vc_fw_action_params *o,
                            vc_error *err)
{
    const vc_pzm_params *q = &ap->pzm;
    memset(o, 0, sizeof *o);
    o->kind = VC_FW_ACTION_PZM;
    for (int i = 0; i < 6; i++) {
        o->cK[i] = 1.0;
        o->cp2[i] = 2;
        o->calpha[i] = 0.0;
    }
    struct {
        int slot;
        double K, p, alpha;
        const char *name;
    } c[3] = {{VC_FW_P_LIP, q->lip_k, q->lip_p, q->lip_alpha, "pawl.lip_p"},
              {VC_FW_P_LOOP, q->loop_k, q->loop_p, q->loop_alpha, "loop.p"},
              {VC_FW_C_STRING, ap->str_k, ap->str_p, ap->str_alpha, "string.p"}};
    for (int i = 0; i < 3; i++) {
        int p2 = half_exponent(c[i].p);
        if (p2 < 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "%s = %g: the real-time action model takes felt exponents "
                                "that are multiples of 1/2 in [1, 4] (no pow on the target)",
                                c[i].name, c[i].p);
        o->cK[c[i].slot] = c[i].K;
        o->cp2[c[i].slot] = p2;
        o->calpha[c[i].slot] = c[i].alpha;
    }
    o->Lf = ap->key_front_arm_m;
    o->r_act = ap->key_actuator_arm_m;
    o->dip = ap->key_dip_m;
    o->h_m = ap->h_mass_kg;
    o->h_I = ap->h_inertia;
    o->h_rcom = ap->h_com_arm_m;
    o->h_Ls = ap->h_strike_arm_m;
    o->h_blow = ap->h_blow_m;
    o->h_Tf = ap->h_friction_Nm;
    o->omega_eps = ap->omega_eps;
    o->pz_rk = q->kapsel_arm_m;
    o->pz_rb = q->beak_arm_m;
    o->pz_rl = q->loop_arm_m;
    o->pz_gap = q->gap_m;
    o->pz_overhang = q->overlap_m + q->stop_shift_m;
    o->pz_ce = q->escape_arm_m;
    o->pz_edge = q->edge_m;
    o->pz_mu = q->lip_mu;
    o->pz_preload = q->spring_preload_N;
    o->pz_k = q->spring_k;
    return finish(ap, h_max_s, o, err);
}

vc_status vc_ctl_action_params(const vc_action_params *ap, double h_max_s,
                               vc_fw_action_params *o, vc_error *err)
{
    vc_status st = vc_action_validate(ap, err);
    if (st != VC_OK)
        return st;
    if (ap->kind == VC_ACTION_PZM)
        return pzm_params(ap, h_max_s, o, err);
    memset(o, 0, sizeof *o);
    struct {
        double K, p, alpha;
        const char *name;
    } c[6] = {
        [VC_FW_C_CAP] = {ap->cap_k, ap->cap_p, ap->cap_alpha, "wippen.cushion_p"},
        [VC_FW_C_JACK] = {ap->jack_k, ap->jack_p, ap->jack_alpha, "jack.felt_p"},
        [VC_FW_C_RAIL] = {ap->rail_k, ap->rail_p, ap->rail_alpha, "hammer.rail_p"},
        [VC_FW_C_STRING] = {ap->str_k, ap->str_p, ap->str_alpha, "string.p"},
        [VC_FW_C_BC] = {ap->bc_k, ap->bc_p, ap->bc_alpha, "backcheck.p"},
        [VC_FW_C_DAMPER] = {ap->d_k, ap->d_p, ap->d_alpha, "damper.p"},
    };
    for (int i = 0; i < 6; i++) {
        int p2 = half_exponent(c[i].p);
        if (p2 < 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "%s = %g: the real-time action model takes felt exponents "
                                "that are multiples of 1/2 in [1, 4] (no pow on the target)",
                                c[i].name, c[i].p);
        o->cK[i] = c[i].K;
        o->cp2[i] = p2;
        o->calpha[i] = c[i].alpha;
    }
    o->Lf = ap->key_front_arm_m;
    o->r_cap = ap->key_capstan_arm_m;
    o->r_act = ap->key_actuator_arm_m;
    o->dip = ap->key_dip_m;
    o->w_I = ap->w_inertia;
    o->w_md = ap->w_mass_moment;
    o->w_rc = ap->w_capstan_arm_m;
    o->w_rj = ap->w_jack_arm_m;
    o->w_Tf = ap->w_friction_Nm;
    o->h_m = ap->h_mass_kg;
    o->h_I = ap->h_inertia;
    o->h_rcom = ap->h_com_arm_m;
    o->h_Ls = ap->h_strike_arm_m;
    o->h_rr = ap->h_roller_arm_m;
    o->h_rt = ap->h_tail_arm_m;
    o->h_blow = ap->h_blow_m;
    o->h_Tf = ap->h_friction_Nm;
    o->rail_gap = ap->rail_gap_m;
    o->letoff = ap->letoff_m;
    o->trip = ap->trip_m;
    o->esc_friction = ap->esc_friction;
    o->rep_preload = ap->rep_preload_N;
    o->rep_k = ap->rep_k;
    o->rep_free = ap->rep_free_m;
    o->rep_drop = ap->rep_drop_m;
    o->bc_check = ap->bc_check_m;
    o->bc_gain = ap->bc_gain;
    o->bc_engage_frac = ap->bc_arm_fraction;
    o->bc_hold = ap->bc_hold_N;
    o->bc_release = ap->bc_release_m;
    o->d_m = ap->d_mass_kg;
    o->d_arm = ap->d_arm_m;
    o->d_engage = ap->d_engage_m;
    o->omega_eps = ap->omega_eps;
    o->kind = VC_FW_ACTION_GRAND;
    return finish(ap, h_max_s, o, err);
}

vc_status vc_ctl_action_key(vc_fw_action_params *o, double m_front_kg, double mass_kg,
                            vc_error *err)
{
    if (!(m_front_kg > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "model key: key mass %g kg is not > 0",
                            m_front_kg);
    if (!(mass_kg < 1e3)) /* a key's mass is grams: 1 t is a typing error, not a key */
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "model key mass %g kg: not below 1000 kg", mass_kg);
    double m = mass_kg < 0.0 ? VC_CTL_KEY_MASS_FRAC * m_front_kg : mass_kg;
    if (o->kind != VC_FW_ACTION_GRAND)
        m = 0.0;
    /* m x'' + c x' + k x critically damped at omega: k = m omega^2, c = 2 m omega */
    o->key_m = m;
    o->key_k = m * VC_CTL_KEY_OMEGA * VC_CTL_KEY_OMEGA;
    o->key_c = 2.0 * m * VC_CTL_KEY_OMEGA;
    o->key_ff = m > 0.0 ? VC_CTL_KEY_FF : 0.0;
    return VC_OK;
}
