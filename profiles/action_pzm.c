/* action_pzm.c - Stein's Prellzungenmechanik (seed 001, 4.2): the hammer hinged on
 * the key (Kapsel), its beak thrown by the sprung pawl (Prellzunge), the felt loops,
 * the string and the key bottom. Contact laws, key and integrator: action_engine.c. */
#include <gsl/gsl_errno.h>
#include <stdlib.h>
#include <string.h>

#include "profiles/action_int.h"

/* The model (planar, rigid, small angles, as action.c; seed 001 4.2, Fig. 10).
 *
 * The key (front dip X, front arm L_f) carries the Kapsel r_k behind its balance
 * pivot, which rises by z_k = r_k X / L_f. The hammer turns about the Kapsel; its
 * state is y = (theta, omega), the rotation from rest in the frame (head rising).
 * Its head (arm L_s in front of the Kapsel) is D = blow - z_k - L_s theta from the
 * string; its beak (arm r_b behind) rises by z_k - r_b theta; its shank rests on a
 * felt loop fixed to the frame at arm r_l. Angle from the horizontal
 * phi = theta - blow / L_s (horizontal at the string, as the grand's).
 *
 * The pawl stands behind the beak, its lip (a block) overhanging the beak tip by
 * s = overlap + stop_shift - c_e theta (c_e: the beak's travel along the lip per
 * radian, the lumped geometry of Fig. 10) and gap above it at rest. The beak meets
 * either the lip's underside (penetration d_p = z_k - r_b theta - gap) or, once it
 * has passed the corner, the pawl's vertical face (penetration s); `side` says
 * which, switching only where the other force is zero:
 *   underside  F_p = e(s) HC(d_p), e = smoothstep(s / edge) (the rounded corner:
 *              the geometric escapement of seed 001 note 3), friction mu F_p along
 *              the lip;
 *   face       F_v = e(d_p) min(HC(s), preload + k s): the pawl yields on its
 *              spring (massless, as the grand's repetition lever), friction mu F_v
 *              on the beak's vertical sliding (seed 001 4.2.1: beak-pawl friction).
 * The pawl's stop sets `overlap` (the regulation by paper plies, seed 001 4.2.1).
 * Felt loop d_l = c_0 - z_k - r_l theta (c_0 its compression at rest), string
 * d_s = -D; Kapsel friction -T tanh(omega_rel / omega_eps) with the rotation
 * relative to the key, omega_rel = omega + V / L_f.
 *
 * Equations (Lagrange with the pivot moving at z_k'' = r_k A / L_f):
 *   I omega' = F_p r_b + F_l r_l - F_s L_s - m d (g + z_k'') cos(phi) + T
 *              + F_v c_e - F_fv r_b - mu F_p c_e tanh(c_e omega / v_eps)
 * and the Kapsel's vertical force on the hammer
 *   P = m (z_k'' + d (cos(phi) omega' - sin(phi) omega^2)) + m g - F_l + F_s + F_p - F_fv,
 * so the action's force at the key front is F = P r_k / L_f - T / L_f (virtual
 * work; the pawl's and the loop's reactions go to the frame). */

#define G ACT_G
#define NY 2

enum { SIDE_BELOW = 0, SIDE_FRONT = 1 };

typedef struct {
    const vc_action_params *p;
    double c0;      /* loop compression at rest */
    int side;
    int in_string;
    int lip_on;     /* the beak pressed the lip at the last step */
    act_peak impact;
} model;

typedef struct {
    double zk, vk, ak;
    double s, dp, D;
    double Fp, Fv, Ffv, Fl, Fs, Tf, Tlip;
    double dl;
    double phi;
} forces;

static const double y_scale[NY] = {1e-3, 1.0};

static void eval_forces(const model *m, double X, double V, double A, const double y[],
                        forces *f)
{
    const vc_action_params *p = m->p;
    const vc_pzm_params *q = &p->pzm;
    double th = y[0], w = y[1];
    double Lf = p->key_front_arm_m, Ls = p->h_strike_arm_m, rb = q->beak_arm_m;
    double rk = q->kapsel_arm_m / Lf;
    f->zk = rk * X;
    f->vk = rk * V;
    f->ak = rk * A;
    f->phi = th - p->h_blow_m / Ls;
    /* pawl */
    double ce = q->escape_arm_m;
    f->s = q->overlap_m + q->stop_shift_m - ce * th;
    double sd = -ce * w;
    f->dp = f->zk - rb * th - q->gap_m;
    double dpd = f->vk - rb * w;
    f->Fp = f->Fv = f->Ffv = f->Tlip = 0.0;
    double v_eps = p->omega_eps * Ls; /* m/s: the regularisation at the head's scale */
    if (m->side == SIDE_BELOW) {
        double e = act_smoothstep(f->s / q->edge_m);
        f->Fp = e * act_hc(f->dp, dpd, q->lip_k, q->lip_p, q->lip_alpha);
        f->Tlip = -q->lip_mu * f->Fp * ce * tanh(ce * w / v_eps);
    } else if (f->s > 0.0) {
        double e = act_smoothstep(f->dp / q->edge_m);
        double hc = act_hc(f->s, sd, q->lip_k, q->lip_p, q->lip_alpha);
        double spring = q->spring_preload_N + q->spring_k * f->s;
        f->Fv = e * (hc < spring ? hc : spring);
        f->Ffv = -q->lip_mu * f->Fv * tanh(dpd / v_eps);
    }
    /* felt loop, string */
    f->dl = m->c0 - f->zk - q->loop_arm_m * th;
    f->Fl = act_hc(f->dl, -f->vk - q->loop_arm_m * w, q->loop_k, q->loop_p, q->loop_alpha);
    f->D = p->h_blow_m - f->zk - Ls * th;
    f->Fs = act_hc(-f->D, f->vk + Ls * w, p->str_k, p->str_p, p->str_alpha);
    /* Kapsel friction, relative to the key (which turns by -X / L_f) */
    f->Tf = -p->h_friction_Nm * tanh((w + V / Lf) / p->omega_eps);
}

static double hammer_acc(const model *m, const double y[], const forces *f)
{
    (void)y;
    const vc_action_params *p = m->p;
    const vc_pzm_params *q = &p->pzm;
    double md = p->h_mass_kg * p->h_com_arm_m;
    return (f->Fp * q->beak_arm_m + f->Fl * q->loop_arm_m - f->Fs * p->h_strike_arm_m -
            md * (G + f->ak) * cos(f->phi) + f->Tf + f->Fv * q->escape_arm_m -
            f->Ffv * q->beak_arm_m + f->Tlip) /
           p->h_inertia;
}

static double front_force(const model *m, const double y[], const forces *f, double wd)
{
    const vc_action_params *p = m->p;
    double d = p->h_com_arm_m, w = y[1];
    double P = p->h_mass_kg * (f->ak + d * (cos(f->phi) * wd - sin(f->phi) * w * w)) +
               p->h_mass_kg * G - f->Fl + f->Fs + f->Fp - f->Ffv;
    double Lf = p->key_front_arm_m;
    return P * p->pzm.kapsel_arm_m / Lf - f->Tf / Lf;
}

static int pzm_rhs(void *mv, double t, const double y[], double X, double V, double A,
                   double dydt[], double *F_front)
{
    (void)t;
    const model *m = mv;
    forces f;
    eval_forces(m, X, V, A, y, &f);
    double wd = hammer_acc(m, y, &f);
    dydt[0] = y[1];
    dydt[1] = wd;
    *F_front = front_force(m, y, &f, wd);
    return GSL_SUCCESS;
}

/* Kinetic (pivot moving at z_k'), gravity and elastic energies. The lip's corner
 * factor and the pawl's spring branch are not potentials (tests keep clear of them). */
static double energy(const model *m, const double y[], const forces *f)
{
    const vc_action_params *p = m->p;
    const vc_pzm_params *q = &p->pzm;
    double mh = p->h_mass_kg, d = p->h_com_arm_m, w = y[1];
    double E = 0.5 * mh * f->vk * f->vk + mh * f->vk * d * w * cos(f->phi) +
               0.5 * p->h_inertia * w * w;
    E += mh * G * (f->zk + d * sin(f->phi));
    if (m->side == SIDE_BELOW)
        E += act_pe(f->dp, q->lip_k, q->lip_p);
    else
        E += act_pe(f->s, q->lip_k, q->lip_p);
    E += act_pe(f->dl, q->loop_k, q->loop_p) + act_pe(-f->D, p->str_k, p->str_p);
    return E;
}

enum { C_LIP, C_FACE, C_STRING, C_LOOP, C_FREE, N_CONTACTS };
static const char *const contact_names[N_CONTACTS] = {"beak-pawl lip", "beak-pawl face",
                                                      "hammer-string", "hammer-loop",
                                                      "hammer-free"};

static int pzm_after_step(void *mv, double t, const double y[], double X, double V, double A,
                          vc_action_result *r)
{
    model *m = mv;
    const vc_action_params *p = m->p;
    forces f;
    eval_forces(m, X, V, A, y, &f);
    int changed = 0;
    /* the beak is against the face it last came from: below the lip or past its corner */
    if (m->side == SIDE_BELOW && f.s <= 0.0 && f.dp > 0.0) {
        m->side = SIDE_FRONT;
        changed = 1;
        vc_action_events *ev = &r->ev;
        if (ev->n_letoff < VC_ACTION_MAX_EVENTS) {
            ev->t_letoff[ev->n_letoff] = t;
            ev->d_letoff[ev->n_letoff] = f.D;
        }
        ev->n_letoff++;
    } else if (m->side == SIDE_FRONT && f.s > 0.0 && f.dp <= 0.0) {
        m->side = SIDE_BELOW;
        changed = 1;
    }
    if (changed)
        eval_forces(m, X, V, A, y, &f);
    double wd = hammer_acc(m, y, &f);
    vc_action_events *ev = &r->ev;
    int in = f.D < 0.0;
    if (!m->in_string && in) {
        if (ev->n_strike < VC_ACTION_MAX_EVENTS) {
            ev->t_strike[ev->n_strike] = t;
            ev->v_strike[ev->n_strike] = f.vk + p->h_strike_arm_m * y[1];
        }
        ev->n_strike++;
    }
    m->in_string = in;
    if (f.Fs > ev->F_string_peak_N)
        ev->F_string_peak_N = f.Fs;
    if (f.D < ev->d_min_m)
        ev->d_min_m = f.D;
    act_peak_update(&m->impact, f.Fs > 0.0, t, f.ak + p->h_strike_arm_m * wd, &ev->t_impact);
    int on[N_CONTACTS];
    on[C_LIP] = f.Fp > 0.0;
    if (m->lip_on && !on[C_LIP] && ev->n_strike == 0) {
        /* the beak leaves the lip before the strike: over the corner, or outrunning
         * the pawl (seed 001 4.2.2); the last one before the strike is the escape */
        ev->t_escape = t;
        ev->d_escape_m = f.D;
    }
    m->lip_on = on[C_LIP];
    on[C_FACE] = f.Fv > 0.0;
    on[C_STRING] = f.Fs > 0.0;
    on[C_LOOP] = f.Fl > 0.0;
    on[C_FREE] = !(on[C_LIP] || on[C_FACE] || on[C_STRING] || on[C_LOOP]);
    act_contacts_update(r, t, on);
    return changed;
}

static void pzm_record(void *mv, int i, double t, const double y[], double X, double V, double A,
                       vc_action_result *r)
{
    (void)t;
    const model *m = mv;
    forces f;
    eval_forces(m, X, V, A, y, &f);
    r->hammer_dist_m[i] = f.D;
    r->energy_J[i] = energy(m, y, &f);
    r->v_hammer_m_per_s[i] = f.vk + m->p->h_strike_arm_m * y[1];
}

vc_status act_pzm_simulate(const vc_action_params *p, const vc_keymotion *km, const double *y0,
                           const vc_action_sim_opts *o, vc_action_result **out, vc_error *err)
{
    const vc_pzm_params *q = &p->pzm;
    model m;
    memset(&m, 0, sizeof m);
    m.p = p;
    /* rest: the loop carries the hammer's weight moment (key up, beak clear of the lip) */
    double phi0 = -p->h_blow_m / p->h_strike_arm_m;
    double T = p->h_mass_kg * G * p->h_com_arm_m * cos(phi0) / q->loop_arm_m;
    m.c0 = pow(T / q->loop_k, 1.0 / q->loop_p);
    m.side = q->overlap_m + q->stop_shift_m > 0.0 ? SIDE_BELOW : SIDE_FRONT;
    double y[ACT_MAX_NY] = {0.0, 0.0};
    if (y0)
        for (int i = 0; i < NY; i++)
            y[i] += y0[i];
    double t_end = o->t_end_s > 0.0 ? o->t_end_s : vc_keymotion_end(km);
    int n = 0;
    vc_status st = act_samples(o->dt_s, t_end, &n, err);
    if (st != VC_OK)
        return st;
    act_model am = {NY, y_scale, 1, pzm_rhs, pzm_after_step, pzm_record, &m};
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

vc_status vc_action_pzm_regulation(const vc_action_params *p, double mass_kg,
                                   const double *shift_m, int n, vc_pzm_regulation_row *rows,
                                   vc_error *err)
{
    if (p->kind != VC_ACTION_PZM)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "the regulation study needs a pzm action (this one is %s)",
                            vc_action_kind_str(p->kind));
    if (!(mass_kg > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "falling mass %g kg (expected > 0)",
                            mass_kg);
    vc_keymotion km;
    vc_keymotion_init(&km);
    vc_status st = vc_keymotion_add(&km, 0.1, 0.0, err);
    if (st != VC_OK)
        return st;
    for (int i = 0; i < n; i++) {
        vc_action_params q = *p;
        q.pzm.stop_shift_m += shift_m[i];
        vc_action_sim_opts o;
        vc_action_sim_opts_default(&o);
        o.mass_kg = mass_kg;
        o.mass_t_s = 0.005;
        vc_action_result *r = NULL;
        if ((st = vc_action_simulate(&q, &km, &o, &r, err)) != VC_OK)
            return st;
        vc_pzm_regulation_row *w = &rows[i];
        memset(w, 0, sizeof *w);
        w->shift_m = shift_m[i];
        const vc_action_events *ev = &r->ev;
        int struck = ev->n_strike > 0, escaped = ev->t_escape >= 0.0;
        if (escaped)
            w->d_escape_m = ev->d_escape_m;
        if (struck)
            w->v_strike_m_per_s = ev->v_strike[0];
        if (struck && escaped && ev->t_impact >= 0.0)
            w->t_escape_s = ev->t_escape - ev->t_impact;
        /* the first string contact must end within 5 ms (not blocked on the string) */
        double contact = -1.0;
        for (int k = 0; k < r->contacts.n; k++)
            if (r->contacts.iv[k].contact == C_STRING) {
                contact = r->contacts.iv[k].t_off_s - r->contacts.iv[k].t_on_s;
                break;
            }
        w->works = struck && escaped && ev->t_escape < ev->t_strike[0] && contact >= 0.0 &&
                   contact < 5e-3;
        vc_action_result_free(&r);
    }
    return VC_OK;
}
