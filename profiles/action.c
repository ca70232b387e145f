/* action.c - reduced grand action: force laws, equations of motion, stiff integration. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "profiles/action_int.h"

/* The model (after seed 001, 3.2 and 4.1.3; seed 000, 2.2.1: planar, rigid bodies,
 * perfect revolute joints, key kinematically driven).
 *
 * Input: the key-front dip X(t) (down-positive) with V, A (vc_keymotion). The key
 * rotates about its balance pivot by theta_k = X / L_f (small-angle lever: a full
 * dip is 2.3 degrees), so a point at arm r behind the pivot rises by r X / L_f.
 *
 * State y = (theta_w, omega_w, theta_h, omega_h, z_d, v_d):
 *   theta_w  wippen rotation about its flange, rising positive (rad)
 *   theta_h  hammer rotation about its flange, rising positive (rad); the hammer is
 *            horizontal at the string (seed 001, 3.3), so its angle from the
 *            horizontal is phi = -blow / L_s + (theta_h - theta_h0)
 *   z_d      damper lift at its key contact (m, up)
 * theta_w0, theta_h0, z_d0 are the static rest (solved by bisection before t = 0).
 *
 * Contacts: Hunt-Crossley laws F = K d^p (1 + 1.5 alpha d') for d > 0, clipped at
 * F >= 0 (action_int.h; restitution e ~ 1 - alpha v_in, Marhefka and Orin 1999).
 * Penetrations (arm x angle, small-angle levers):
 *   capstan/cushion  d_c = r_c X / L_f - r_wc theta_w
 *   jack/roller      d_j = r_wj theta_w - r_hr theta_h, times the engagement e
 *   string           d_s = L_s (theta_h - theta_hs), theta_hs = theta_h0 + blow / L_s
 *   backcheck        d_b = (r_t / L_s) (D - D_c(X)), hammer-string distance
 *                    D = blow - L_s (theta_h - theta_h0), catch line
 *                    D_c = check + gain (dip - X); armed only while X > engage dip;
 *                    once the tail rests on it, friction holds it (tension up to
 *                    `hold`) until the key rises by `release` (seed 001 4.1.2-4.1.3)
 *   damper lift      d_d = (r_d / L_f)(X - X_d) - z_d;  damper rest d_r = -z_d
 *   hammer rest rail d_r = D - blow - rail_gap (on the frame: catches a hammer that
 *                    falls back faster than the key returns)
 * Escapement: the jack top trips out over `trip` of jack travel ending where the
 * hammer stands at the let-off distance (jack felt compressed by the hammer's
 * weight): u = (r_wj theta_w - y_lo + trip) / trip. While 0 < u < 1 the jack toe
 * presses on the let-off button, which loads the wippen with esc_friction b(u) F_j,
 * b = smoothstep(4u) (the harsh point, seed 000 Fig. 23 phase C); the jack top leaves
 * the roller over the last 15 % of the trip, e = 1 - smoothstep((u - 0.85) / 0.15)
 * (a fast but continuous release, so no event location is needed). Once u >= 1
 * the jack is out (e = 0) until the wippen is back below the button (u <= 0) with
 * the jack top clear of the roller (the double-escapement reset, seed 001 4.1.3).
 * Repetition lever: massless, its free top rep_free above the jack top, stopped by
 * the drop screw at the roller height of the hammer at `drop`. While the roller's
 * elastic felt force is below the spring force (preload + k compression) the lever
 * sits on a stop and the felt (with its damping) carries the roller; otherwise the
 * lever follows the roller and pushes with the spring force. The wippen carries that
 * force or, when the lever rests on the drop screw, the spring force (continuous).
 * Friction: flange torques -T tanh(omega / omega_eps) (regularised Coulomb).
 *
 * Equations of motion:
 *   I_w omega_w' = F_c r_wc - (F_j + F_esc + F_rw) r_wj - (m d)_w g + T_fw
 *   I_h omega_h' = (F_j + F_r) r_hr + (F_rail - F_s) L_s + F_b r_t - m_h g d_h cos(phi) + T_fh
 *   (F_rw = F_r + F_screw: the repetition spring's reaction on the wippen; F_b < 0
 *   while a caught tail is held)
 *   m_d v_d'     = F_d + F_dr - m_d g
 * Outputs: the action's force at the key front by virtual work,
 *   F_front_action = F_c r_c / L_f + F_b gain r_t / L_s + F_d r_d / L_f,
 * the coil (arm r_a): x = r_a X / L_f, F = F_front_action L_f / r_a; and the force a
 * finger feels, F_front = F_front_action + key friction + key bed - key balance g.
 *
 * Integration: GSL odeiv2 BDF (msbdf, variable order 1-5, A(alpha)-stable) with a
 * finite-difference Jacobian. Contact onsets need no events: for p > 1 the laws are
 * C1 at d = 0 and the step control resolves them. The discrete states (jack in/out,
 * backcheck armed, tail caught) are checked after every accepted step and the
 * stepper is reset at each switch; all switch where their force is zero except the
 * release of a caught tail, which drops at most `hold` (a real friction release). */

#define NY 6
#define G ACT_G

enum { JACK_IN = 0, JACK_OUT = 1 };
#define U_RELEASE 0.85 /* trip fraction where the jack top starts leaving the roller */
#define BC_HOLD_K 2e4  /* N/m at the tail: stiffness of the backcheck's friction hold */
/* Its damping is critical, 2 sqrt(K I) / r_tail on the hammer's inertia seen at the tail
 * (31 N s/m for the grand; 5 N s/m, zeta 0.16, before issue 23's third pass): friction
 * on leather holds without ringing, and an underdamped hold made the held hammer leave
 * and re-take it in a slow cycle (docs/haptic.md, "The hold's damping"). */

typedef struct {
    const vc_action_params *p;
    double th_w0, th_h0, z_d0;   /* static rest */
    double th_hs;                /* hammer angle at string contact */
    double y_lo;                 /* jack-top height where the jack is out */
    double y_ds;                 /* roller height where the drop screw stops the lever */
    int jack;                    /* JACK_IN / JACK_OUT */
    int releasing;               /* jack past U_RELEASE (let-off recorded) */
    int toe_on;                  /* jack in with its toe on the let-off button (0 < u) */
    int bc_armed;
    int bc_caught;               /* tail held by the backcheck's friction */
    double bc_X;                 /* key-front dip when it was caught */
    double bc_hold_c;            /* N s/m: the hold's critical damping (BC_HOLD_K above) */
    int in_string;               /* hammer in contact with the string */
    act_peak impact;             /* peak head deceleration in the first string contact */
} model;

/* All the forces at one state (for the RHS, the outputs and the energy). */
typedef struct {
    double X, V, A;
    double Fc, Fj, Fesc, Fr, Fscrew, Fs, Fb, Fd, Fdr;
    double Tfw, Tfh;
    double dc, dj, ds, db, dd, ddr, drail; /* penetrations */
    double Frail;                     /* hammer rest rail (on the frame) */
    double u, e;
    double D;                         /* hammer-string distance */
    double front_action;
} forces;

static void eval_forces(const model *m, double X, double V, double A, const double y[],
                        forces *f)
{
    const vc_action_params *p = m->p;
    f->X = X;
    f->V = V;
    f->A = A;
    double thw = y[0], ww = y[1], thh = y[2], wh = y[3], zd = y[4], vd = y[5];
    double Lf = p->key_front_arm_m, Ls = p->h_strike_arm_m;

    /* capstan / wippen cushion */
    f->dc = p->key_capstan_arm_m * X / Lf - p->w_capstan_arm_m * thw;
    double dcd = p->key_capstan_arm_m * V / Lf - p->w_capstan_arm_m * ww;
    f->Fc = act_hc(f->dc, dcd, p->cap_k, p->cap_p, p->cap_alpha);

    /* jack / roller with escapement */
    double yj = p->w_jack_arm_m * thw, yr = p->h_roller_arm_m * thh;
    f->dj = yj - yr;
    double djd = p->w_jack_arm_m * ww - p->h_roller_arm_m * wh;
    f->u = (yj - m->y_lo + p->trip_m) / p->trip_m;
    f->e = m->jack == JACK_OUT ? 0.0 : 1.0 - act_smoothstep((f->u - U_RELEASE) / (1.0 - U_RELEASE));
    f->Fj = f->e * act_hc(f->dj, djd, p->jack_k, p->jack_p, p->jack_alpha);
    double b = act_smoothstep(4.0 * f->u);
    f->Fesc = (f->u > 0.0 && f->u < 1.0 && m->jack == JACK_IN) ? p->esc_friction * b * f->Fj : 0.0;

    /* repetition lever and drop screw (roller-height frame) */
    double yfree = yj + p->rep_free_m;
    double ylim = yfree < m->y_ds ? yfree : m->y_ds;
    double pen = ylim - yr;
    f->Fr = 0.0;
    f->Fscrew = 0.0;
    double comp_r = yfree - yr;
    if (pen > 0.0) {
        /* the lever sits on a stop (its wippen stop or the drop screw) while the elastic
         * felt force is below the spring's; only then does the felt's damping act on
         * the relative motion of stop and roller. Otherwise the massless lever follows
         * the roller and pushes with the spring force. */
        double pend = (yfree < m->y_ds ? p->w_jack_arm_m * ww : 0.0) - p->h_roller_arm_m * wh;
        double spring = comp_r > 0.0 ? p->rep_preload_N + p->rep_k * comp_r : 0.0;
        double elastic = act_hc(pen, 0.0, p->jack_k, p->jack_p, 0.0);
        if (elastic < spring) {
            double felt = act_hc(pen, pend, p->jack_k, p->jack_p, p->jack_alpha);
            f->Fr = felt < spring ? felt : spring;
        } else {
            f->Fr = spring;
        }
    }
    if (yfree > m->y_ds) {
        double c = yfree - m->y_ds;
        double felt = act_hc(c, 0.0, p->jack_k, p->jack_p, 0.0);
        double spring = p->rep_preload_N + p->rep_k * c;
        double s = felt < spring ? felt : spring;
        f->Fscrew = s > f->Fr ? s - f->Fr : 0.0;
    }

    /* string */
    f->ds = Ls * (thh - m->th_hs);
    f->Fs = act_hc(f->ds, Ls * wh, p->str_k, p->str_p, p->str_alpha);
    f->D = p->h_blow_m - Ls * (thh - m->th_h0);
    f->drail = f->D - p->h_blow_m - p->rail_gap_m;
    f->Frail = act_hc(f->drail, -Ls * wh, p->rail_k, p->rail_p, p->rail_alpha);

    /* backcheck */
    double Dc = p->bc_check_m + p->bc_gain * (p->key_dip_m - X);
    double rt = p->h_tail_arm_m / Ls;
    f->db = rt * (f->D - Dc);
    double dbd = rt * (-Ls * wh + p->bc_gain * V);
    f->Fb = m->bc_armed ? act_hc(f->db, dbd, p->bc_k, p->bc_p, p->bc_alpha) : 0.0;
    if (m->bc_caught && f->db < 0.0) {
        /* held tail: friction resists it leaving, up to the hold force (stiff spring
         * and damper on the separation, clipped at hold) */
        double ten = -BC_HOLD_K * f->db - m->bc_hold_c * dbd;
        if (ten < 0.0)
            ten = 0.0;
        if (ten > p->bc_hold_N)
            ten = p->bc_hold_N;
        f->Fb = -ten;
    }

    /* damper */
    double rd = p->d_arm_m / Lf;
    f->dd = rd * (X - p->d_engage_m) - zd;
    f->Fd = act_hc(f->dd, rd * V - vd, p->d_k, p->d_p, p->d_alpha);
    f->ddr = -zd;
    f->Fdr = act_hc(f->ddr, -vd, p->d_k, p->d_p, p->d_alpha);

    /* flange friction */
    f->Tfw = -p->w_friction_Nm * tanh(ww / p->omega_eps);
    f->Tfh = -p->h_friction_Nm * tanh(wh / p->omega_eps);

    f->front_action = f->Fc * p->key_capstan_arm_m / Lf + f->Fb * p->bc_gain * rt +
                      f->Fd * rd;
}

static double hammer_phi(const model *m, double thh)
{
    return -m->p->h_blow_m / m->p->h_strike_arm_m + (thh - m->th_h0);
}

static void accelerations(const model *m, const double y[], const forces *f, double acc[3])
{
    const vc_action_params *p = m->p;
    acc[0] = (f->Fc * p->w_capstan_arm_m - (f->Fj + f->Fesc + f->Fr + f->Fscrew) * p->w_jack_arm_m -
              p->w_mass_moment * G + f->Tfw) /
             p->w_inertia;
    acc[1] = ((f->Fj + f->Fr) * p->h_roller_arm_m - f->Fs * p->h_strike_arm_m +
              (f->Fb * p->h_tail_arm_m + f->Frail * p->h_strike_arm_m) -
              p->h_mass_kg * G * p->h_com_arm_m * cos(hammer_phi(m, y[2])) +
              f->Tfh) /
             p->h_inertia;
    acc[2] = (f->Fd + f->Fdr - p->d_mass_kg * G) / p->d_mass_kg;
}

static int grand_rhs(void *mv, double t, const double y[], double X, double V, double A,
                     double dydt[], double *F_front)
{
    (void)t;
    const model *m = mv;
    forces f;
    eval_forces(m, X, V, A, y, &f);
    double acc[3];
    accelerations(m, y, &f, acc);
    dydt[0] = y[1];
    dydt[1] = acc[0];
    dydt[2] = y[3];
    dydt[3] = acc[1];
    dydt[4] = y[5];
    dydt[5] = acc[2];
    *F_front = f.front_action;
    return GSL_SUCCESS;
}

static const double y_scale[NY] = {1e-3, 1.0, 1e-3, 1.0, 1e-4, 0.1};

static double energy(const model *m, const double y[], const forces *f)
{
    const vc_action_params *p = m->p;
    double E = 0.5 * p->w_inertia * y[1] * y[1] + 0.5 * p->h_inertia * y[3] * y[3] +
               0.5 * p->d_mass_kg * y[5] * y[5];
    E += p->w_mass_moment * G * y[0];
    E += p->h_mass_kg * G * p->h_com_arm_m * sin(hammer_phi(m, y[2]));
    E += p->d_mass_kg * G * y[4];
#define PE(d, K, pp) ((d) > 0.0 ? (K) * pow((d), (pp) + 1.0) / ((pp) + 1.0) : 0.0)
    E += PE(f->dc, p->cap_k, p->cap_p);
    if (m->jack == JACK_IN && f->u <= 0.0)
        E += PE(f->dj, p->jack_k, p->jack_p);
    E += PE(f->ds, p->str_k, p->str_p);
    if (m->bc_armed)
        E += PE(f->db, p->bc_k, p->bc_p);
    E += PE(f->dd, p->d_k, p->d_p) + PE(f->ddr, p->d_k, p->d_p);
    E += PE(f->drail, p->rail_k, p->rail_p);
#undef PE
    return E;
}

/* ---- static rest: nested bisection (each equilibrium is monotone in its angle) ---- */

static double hammer_residual(model *m, double thw, double thh)
{
    double y[NY] = {thw, 0.0, thh, 0.0, m->z_d0, 0.0};
    forces f;
    eval_forces(m, 0.0, 0.0, 0.0, y, &f);
    double acc[3];
    accelerations(m, y, &f, acc);
    return acc[1];
}

static double bisect_hammer(model *m, double thw)
{
    /* the roller sits at most 5 mm below the jack top (felt compression) */
    double lo = (m->p->w_jack_arm_m * thw - 5e-3) / m->p->h_roller_arm_m;
    double top = m->p->rep_free_m > 0.0 ? m->p->rep_free_m : 0.0;
    double hi = (m->p->w_jack_arm_m * thw + top + 1e-3) / m->p->h_roller_arm_m;
    for (int it = 0; it < 200 && hi - lo > 1e-15; it++) {
        double mid = 0.5 * (lo + hi);
        if (hammer_residual(m, thw, mid) > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static double wippen_residual(model *m, double thw)
{
    double thh = bisect_hammer(m, thw);
    double y[NY] = {thw, 0.0, thh, 0.0, m->z_d0, 0.0};
    forces f;
    eval_forces(m, 0.0, 0.0, 0.0, y, &f);
    double acc[3];
    accelerations(m, y, &f, acc);
    return acc[0];
}

static vc_status solve_rest(model *m, vc_error *err)
{
    const vc_action_params *p = m->p;
    /* key fixed at X = 0, far-away stops during the solve */
    m->th_h0 = 0.0;
    m->th_hs = 1.0;
    m->y_lo = 1.0;
    m->y_ds = 1.0;
    m->jack = JACK_IN;
    m->bc_armed = 0;
    m->z_d0 = -pow(p->d_mass_kg * G / p->d_k, 1.0 / p->d_p);
    double lo = -5e-3 / p->w_capstan_arm_m, hi = 0.0;
    if (wippen_residual(m, lo) < 0.0 || wippen_residual(m, hi) > 0.0)
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                            "action rest position not bracketed (felts too soft?)");
    for (int it = 0; it < 200 && hi - lo > 1e-15; it++) {
        double mid = 0.5 * (lo + hi);
        if (wippen_residual(m, mid) > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    m->th_w0 = 0.5 * (lo + hi);
    m->th_h0 = bisect_hammer(m, m->th_w0);
    double Ls = p->h_strike_arm_m;
    m->th_hs = m->th_h0 + p->h_blow_m / Ls;
    m->bc_hold_c = 2.0 * sqrt(BC_HOLD_K * p->h_inertia) / p->h_tail_arm_m;
    /* jack felt compression with the whole hammer on it, near horizontal */
    double w_roller = p->h_mass_kg * G * p->h_com_arm_m / p->h_roller_arm_m;
    double comp = pow(w_roller / p->jack_k, 1.0 / p->jack_p);
    m->y_lo = p->h_roller_arm_m * (m->th_h0 + (p->h_blow_m - p->letoff_m) / Ls) + comp +
              (1.0 - U_RELEASE) * p->trip_m;
    m->y_ds = p->h_roller_arm_m * (m->th_h0 + (p->h_blow_m - p->rep_drop_m) / Ls);
    return VC_OK;
}

/* ---- simulation ---- */

void vc_action_sim_opts_default(vc_action_sim_opts *o)
{
    o->dt_s = 1e-4;
    o->t_end_s = 0.0;
    o->max_steps = 20000000;
    o->mass_kg = 0.0;
    o->mass_t_s = 0.0;
}

static void update_modes(model *m, double t, const double y[], double X, double V, double A,
                         vc_action_result *r, int *changed)
{
    const vc_action_params *p = m->p;
    forces f;
    eval_forces(m, X, V, A, y, &f);
    *changed = 0;
    if (m->jack == JACK_IN && !m->toe_on && f.u > 0.0) {
        /* the toe meets the button: the harsh point (phase C) begins */
        m->toe_on = 1;
        if (r->ev.n_trip < VC_ACTION_MAX_EVENTS)
            r->ev.t_trip[r->ev.n_trip] = t;
        r->ev.n_trip++;
    } else if (m->toe_on && (f.u <= 0.0 || m->jack == JACK_OUT)) {
        m->toe_on = 0;
    }
    if (m->jack == JACK_IN && !m->releasing && f.u >= U_RELEASE) {
        /* let-off: the jack top starts to leave the roller */
        m->releasing = 1;
        vc_action_events *ev = &r->ev;
        if (ev->n_letoff < VC_ACTION_MAX_EVENTS) {
            ev->t_letoff[ev->n_letoff] = t;
            ev->d_letoff[ev->n_letoff] = f.D;
        }
        ev->n_letoff++;
    }
    if (m->jack == JACK_IN && m->releasing && f.u < 0.5)
        m->releasing = 0;
    if (m->jack == JACK_IN && f.u >= 1.0) {
        m->jack = JACK_OUT;
        m->releasing = 0;
        *changed = 1;
    } else if (m->jack == JACK_OUT && f.u <= 0.0 && f.dj < -0.02 * p->trip_m) {
        m->jack = JACK_IN;
        *changed = 1;
    }
    double engage = p->bc_arm_fraction * p->key_dip_m;
    if (!m->bc_armed && f.X > engage && f.db < 0.0) {
        m->bc_armed = 1;
        *changed = 1;
    } else if (m->bc_armed && !m->bc_caught && f.X < engage && f.db <= 0.0) {
        m->bc_armed = 0;
        *changed = 1;
    }
    /* caught: the tail has come to rest on the backcheck (pressed, slower than
     * 1 mm/s); freed when the key rises by bc_release_m (or falls out of the path) */
    double rt = p->h_tail_arm_m / p->h_strike_arm_m;
    if (m->bc_armed && !m->bc_caught && f.db > 0.0 && fabs(rt * p->h_strike_arm_m * y[3]) < 1e-3) {
        m->bc_caught = 1;
        m->bc_X = f.X;
        *changed = 1;
        if (r->ev.n_catch < VC_ACTION_MAX_EVENTS)
            r->ev.t_catch[r->ev.n_catch] = t;
        r->ev.n_catch++;
    } else if (m->bc_caught && (f.X < m->bc_X - p->bc_release_m || f.X < engage)) {
        m->bc_caught = 0;
        *changed = 1;
    } else if (m->bc_caught && f.X > m->bc_X) {
        m->bc_X = f.X;
    }
}

static void track_events(const model *m, double t, const forces *f, vc_action_result *r)
{
    vc_action_events *ev = &r->ev;
    if (f->Fs > ev->F_string_peak_N)
        ev->F_string_peak_N = f->Fs;
    if (f->D < ev->d_min_m)
        ev->d_min_m = f->D;
    if (ev->t_damper < 0.0 && f->Fd > 0.05 * m->p->d_mass_kg * G)
        ev->t_damper = t;
}

/* Contacts of the time-event diagram (seed 001 Fig. 9). */
enum {
    C_CAPSTAN, C_JACK, C_DOLLY, C_REP, C_STRING, C_CATCH, C_RAIL, C_DAMPER, C_FREE, N_CONTACTS
};
static const char *const contact_names[N_CONTACTS] = {
    "key-wippen", "jack-roller", "jack-dolly",  "repetition-roller", "hammer-string",
    "hammer-catch", "hammer-rail", "key-damper", "hammer-free"};

/* After each accepted step: contact modes, strikes, events and contact intervals. */
static int grand_after_step(void *mv, double t, const double y[], double X, double V, double A,
                            vc_action_result *r)
{
    model *m = mv;
    const vc_action_params *p = m->p;
    int changed = 0;
    update_modes(m, t, y, X, V, A, r, &changed);
    forces fs;
    eval_forces(m, X, V, A, y, &fs);
    if (!m->in_string && fs.ds > 0.0) {
        m->in_string = 1;
        vc_action_events *ev = &r->ev;
        if (ev->n_strike < VC_ACTION_MAX_EVENTS) {
            ev->t_strike[ev->n_strike] = t;
            ev->v_strike[ev->n_strike] = p->h_strike_arm_m * y[3];
        }
        ev->n_strike++;
    } else if (m->in_string && fs.ds <= 0.0) {
        m->in_string = 0;
    }
    track_events(m, t, &fs, r);
    double acc[3];
    accelerations(m, y, &fs, acc);
    act_peak_update(&m->impact, fs.Fs > 0.0, t, p->h_strike_arm_m * acc[1], &r->ev.t_impact);
    int on[N_CONTACTS];
    on[C_CAPSTAN] = fs.Fc > 0.0;
    on[C_JACK] = fs.Fj > 0.0;
    on[C_DOLLY] = m->toe_on;
    on[C_REP] = fs.Fr > 0.0;
    on[C_STRING] = fs.Fs > 0.0;
    on[C_CATCH] = fs.Fb != 0.0;
    on[C_RAIL] = fs.Frail > 0.0;
    on[C_DAMPER] = fs.Fd > 0.0;
    on[C_FREE] = !(on[C_JACK] || on[C_REP] || on[C_STRING] || on[C_CATCH] || on[C_RAIL]);
    act_contacts_update(r, t, on);
    return changed;
}

static void grand_record(void *mv, int i, double t, const double y[], double X, double V,
                         double A, vc_action_result *r)
{
    (void)t;
    const model *m = mv;
    forces f;
    eval_forces(m, X, V, A, y, &f);
    r->hammer_dist_m[i] = f.D;
    r->energy_J[i] = energy(m, y, &f);
    r->v_hammer_m_per_s[i] = m->p->h_strike_arm_m * y[3];
}

vc_status vc_action_simulate_from(const vc_action_params *p, const vc_keymotion *km,
                                  const double *y0, const vc_action_sim_opts *o,
                                  vc_action_result **out, vc_error *err)
{
    *out = NULL;
    vc_status st = vc_action_validate(p, err);
    if (st != VC_OK)
        return st;
    vc_action_sim_opts def;
    if (!o) {
        vc_action_sim_opts_default(&def);
        o = &def;
    }
    if (p->kind == VC_ACTION_PZM)
        return act_pzm_simulate(p, km, y0, o, out, err);
    model m;
    memset(&m, 0, sizeof m);
    m.p = p;
    st = solve_rest(&m, err);
    if (st != VC_OK)
        return st;
    double y[ACT_MAX_NY] = {m.th_w0, 0.0, m.th_h0, 0.0, m.z_d0, 0.0};
    if (y0)
        for (int i = 0; i < NY; i++)
            y[i] += y0[i];
    double t_end = o->t_end_s > 0.0 ? o->t_end_s : vc_keymotion_end(km);
    int n = 0;
    if ((st = act_samples(o->dt_s, t_end, &n, err)) != VC_OK)
        return st;
    act_model am = {NY, y_scale, 0, grand_rhs, grand_after_step, grand_record, &m};
    vc_action_result *r = NULL;
    if ((st = act_result_new(p, n, o->dt_s, &r, err)) == VC_OK) {
        act_contacts_init(r, contact_names, N_CONTACTS);
        st = act_run(&am, p, km, y, n, o->dt_s, o, r, err);
    }
    if (st != VC_OK) {
        vc_action_result_free(&r);
        return st;
    }
    *out = r;
    return VC_OK;
}

vc_status vc_action_simulate(const vc_action_params *p, const vc_keymotion *km,
                             const vc_action_sim_opts *o, vc_action_result **out,
                             vc_error *err)
{
    return vc_action_simulate_from(p, km, NULL, o, out, err);
}

vc_status vc_action_static_weights(const vc_action_params *p, double lo_m, double hi_m,
                                   double *down_kg, double *up_kg, vc_error *err)
{
    vc_keymotion km;
    vc_keymotion_init(&km);
    vc_status st = vc_keymotion_move_to(&km, p->key_dip_m, 0.01, 0.05, 0.05, err);
    if (st == VC_OK)
        st = vc_keymotion_add(&km, 0.2, 0.0, err);
    if (st == VC_OK)
        st = vc_keymotion_move_to(&km, 0.0, 0.01, 0.05, 0.05, err);
    if (st != VC_OK)
        return st;
    vc_action_sim_opts o;
    vc_action_sim_opts_default(&o);
    o.dt_s = 1e-3;
    vc_action_result *r = NULL;
    st = vc_action_simulate(p, &km, &o, &r, err);
    if (st != VC_OK)
        return st;
    double sd = 0.0, su = 0.0;
    int nd = 0, nu = 0;
    vc_profile *pr = r->profile;
    for (int i = 0; i < pr->n; i++) {
        double X = r->x_front_m[i];
        if (X < lo_m || X > hi_m)
            continue;
        if (pr->v_m_per_s[i] > 1e-6) {
            sd += r->F_front_N[i];
            nd++;
        } else if (pr->v_m_per_s[i] < -1e-6) {
            su += r->F_front_N[i];
            nu++;
        }
    }
    vc_action_result_free(&r);
    if (nd == 0 || nu == 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "no samples between %g and %g m of dip", lo_m, hi_m);
    *down_kg = sd / nd / G;
    *up_kg = su / nu / G;
    return VC_OK;
}
