/* vc_fw_action.c - the real-time action model: profiles/action.c's reduced grand action
 * (same state, force laws, discrete modes and rest) in fixed sub-steps, freestanding.
 * Method, step and stability limit: vc_fw.h and docs/haptic.md. */
#include "vc_fw.h"

typedef vc_fw_real R;

#define U_RELEASE ((R)0.85) /* trip fraction where the jack top leaves the roller */
#define BC_HOLD_K ((R)2e4)  /* N/m: the caught tail's friction hold (as action.c) */
#define BC_HOLD_C ((R)5.0)  /* N s/m: its damping */

/* ---- small maths without libm ---- */

static R fw_abs(R x) { return x < 0 ? -x : x; }

/* VC_FW_SQRT (not the default, so every existing build is unchanged): a correctly
 * rounded square root of the target instead of the Newton iteration below, e.g.
 * -DVC_FW_SQRT=__builtin_sqrtf -fno-math-errno, the M4F's vsqrt.f32 (14 cycles for what
 * the iteration's six divisions take each; docs/firmware.md, "With the action model"). */
#ifdef VC_FW_SQRT
static R fw_sqrt(R x)
{
    return x > 0 ? VC_FW_SQRT(x) : 0;
}
#else
/* sqrt by scaling into [1/4, 4] and six Newton steps (quadratic convergence from
 * (1 + x)/2: relative error 0.25 -> 1e-16; Press et al., Numerical Recipes 9.4). */
static R fw_sqrt(R x)
{
    if (!(x > 0))
        return 0;
    R s = 1;
    for (int i = 0; i < 600 && x > 4; i++) {
        x *= (R)0.25;
        s *= 2;
    }
    for (int i = 0; i < 600 && x < (R)0.25; i++) {
        x *= 4;
        s *= (R)0.5;
    }
    R g = (R)0.5 * (1 + x);
    for (int i = 0; i < 6; i++)
        g = (R)0.5 * (g + x / g);
    return g * s;
}
#endif

/* d^(p2/2) for d > 0: integer power times sqrt for the half. */
static R fw_powh(R d, int p2)
{
    R r = 1;
    for (int i = 0; i < p2 / 2; i++)
        r *= d;
    if (p2 & 1)
        r *= fw_sqrt(d);
    return r;
}

/* exp(y) for 0 <= y <= 40: halve until y <= 1/2, Taylor to y^14 (term 1e-17), square
 * back (Muller, Elementary Functions, 2006, 11.2: argument reduction by halving). */
static R fw_exp_pos(R y)
{
    int k = 0;
    while (y > (R)0.5 && k < 8) {
        y *= (R)0.5;
        k++;
    }
    /* 1/n! as products of the reciprocals 1/n (no division on the target) */
    static const R inv_n[15] = {0,     1,          1.0 / 2,  1.0 / 3,  1.0 / 4,
                                1.0 / 5, 1.0 / 6,  1.0 / 7,  1.0 / 8,  1.0 / 9,
                                1.0 / 10, 1.0 / 11, 1.0 / 12, 1.0 / 13, 1.0 / 14};
    R term = 1, sum = 1;
    for (int n = 1; n <= 14; n++) {
        term *= y * inv_n[n];
        sum += term;
    }
    for (int i = 0; i < k; i++)
        sum *= sum;
    return sum;
}

/* tanh(x) = sign(x) (1 - 2 / (exp(2|x|) + 1)); |x| >= 19: tanh = +-1 to 1e-16. */
static R fw_tanh(R x)
{
    R a = fw_abs(x);
    R t = a >= 19 ? 1 : 1 - 2 / (fw_exp_pos(2 * a) + 1);
    return x < 0 ? -t : t;
}

/* cos and sin by Taylor series to x^13 (|x| < 1 rad: error < 1e-11; the hammer angle
 * stays within 0.5 rad, error < 1e-16). */
static void fw_cossin(R x, R *c, R *s)
{
    /* term ratios -1/((2n-1) 2n) and -1/(2n (2n+1)), precomputed (no division) */
    static const R rc[6] = {-1.0 / 2, -1.0 / 12, -1.0 / 30, -1.0 / 56, -1.0 / 90, -1.0 / 132};
    static const R rs[6] = {-1.0 / 6, -1.0 / 20, -1.0 / 42, -1.0 / 72, -1.0 / 110, -1.0 / 156};
    R x2 = x * x, tc = 1, ts = x, sc = 1, ss = x;
    for (int n = 0; n < 6; n++) {
        tc *= x2 * rc[n];
        ts *= x2 * rs[n];
        sc += tc;
        ss += ts;
    }
    *c = sc;
    *s = ss;
}

/* Hunt-Crossley contact K d^p (1 + 1.5 alpha d'), clipped at >= 0 (action.c). */
static R hc(const vc_fw_action_params *p, int c, R d, R dd)
{
    if (d <= 0)
        return 0;
    R f = p->cK[c] * fw_powh(d, p->cp2[c]) * (1 + (R)1.5 * p->calpha[c] * dd);
    return f > 0 ? f : 0;
}

static R hc_elastic(const vc_fw_action_params *p, int c, R d)
{
    return d > 0 ? p->cK[c] * fw_powh(d, p->cp2[c]) : 0;
}

static R smoothstep(R u)
{
    if (u <= 0)
        return 0;
    if (u >= 1)
        return 1;
    return u * u * (3 - 2 * u);
}

/* ---- forces: profiles/action.c eval_forces, term for term ---- */

typedef struct {
    R Fc, Fj, Fesc, Fr, Fscrew, Fs, Fb, Fd, Fdr, Frail, Tfw, Tfh;
    R dj, ds, db, u, D, front;
} forces;

static void eval_forces(const vc_fw_action *s, const R y[6], R X, R V, int no_key, forces *f)
{
    const vc_fw_action_params *p = &s->p;
    if (no_key) {
        X = 0;
        V = 0;
    }
    R thw = y[0], ww = y[1], thh = y[2], wh = y[3], zd = y[4], vd = y[5];
    R Lf = p->Lf, Ls = p->h_Ls;

    R dc = p->r_cap * X / Lf - p->w_rc * thw;
    R dcd = p->r_cap * V / Lf - p->w_rc * ww;
    f->Fc = hc(p, VC_FW_C_CAP, dc, dcd);

    R yj = p->w_rj * thw, yr = p->h_rr * thh;
    f->dj = yj - yr;
    R djd = p->w_rj * ww - p->h_rr * wh;
    f->u = (yj - s->y_lo + p->trip) / p->trip;
    R e = s->jack_out ? 0 : 1 - smoothstep((f->u - U_RELEASE) / (1 - U_RELEASE));
    f->Fj = e * hc(p, VC_FW_C_JACK, f->dj, djd);
    R b = smoothstep(4 * f->u);
    f->Fesc = (f->u > 0 && f->u < 1 && !s->jack_out) ? p->esc_friction * b * f->Fj : 0;

    R yfree = yj + p->rep_free;
    R ylim = yfree < s->y_ds ? yfree : s->y_ds;
    R pen = ylim - yr;
    f->Fr = 0;
    f->Fscrew = 0;
    R comp_r = yfree - yr;
    if (pen > 0) {
        R pend = (yfree < s->y_ds ? p->w_rj * ww : 0) - p->h_rr * wh;
        R spring = comp_r > 0 ? p->rep_preload + p->rep_k * comp_r : 0;
        R elastic = hc_elastic(p, VC_FW_C_JACK, pen);
        if (elastic < spring) {
            R felt = hc(p, VC_FW_C_JACK, pen, pend);
            f->Fr = felt < spring ? felt : spring;
        } else {
            f->Fr = spring;
        }
    }
    if (yfree > s->y_ds) {
        R c = yfree - s->y_ds;
        R felt = hc_elastic(p, VC_FW_C_JACK, c);
        R spring = p->rep_preload + p->rep_k * c;
        R sc = felt < spring ? felt : spring;
        f->Fscrew = sc > f->Fr ? sc - f->Fr : 0;
    }

    f->ds = Ls * (thh - s->th_hs);
    f->Fs = hc(p, VC_FW_C_STRING, f->ds, Ls * wh);
    f->D = p->h_blow - Ls * (thh - s->th_h0);
    R drail = f->D - p->h_blow - p->rail_gap;
    f->Frail = hc(p, VC_FW_C_RAIL, drail, -Ls * wh);

    R Dc = p->bc_check + p->bc_gain * (p->dip - X);
    R rt = p->h_rt / Ls;
    f->db = rt * (f->D - Dc);
    R dbd = rt * (-Ls * wh + p->bc_gain * V);
    f->Fb = s->bc_armed ? hc(p, VC_FW_C_BC, f->db, dbd) : 0;
    if (s->bc_caught && f->db < 0) {
        R ten = -BC_HOLD_K * f->db - BC_HOLD_C * dbd;
        if (ten < 0)
            ten = 0;
        if (ten > p->bc_hold)
            ten = p->bc_hold;
        f->Fb = -ten;
    }

    R rd = p->d_arm / Lf;
    R dd = rd * (X - p->d_engage) - zd;
    f->Fd = hc(p, VC_FW_C_DAMPER, dd, rd * V - vd);
    f->Fdr = hc(p, VC_FW_C_DAMPER, -zd, -vd);

    f->Tfw = -p->w_Tf * fw_tanh(ww / p->omega_eps);
    f->Tfh = -p->h_Tf * fw_tanh(wh / p->omega_eps);

    f->front = f->Fc * p->r_cap / Lf + f->Fb * p->bc_gain * rt + f->Fd * rd;
}

static void accelerations(const vc_fw_action *s, const R y[6], const forces *f, R acc[3])
{
    const vc_fw_action_params *p = &s->p;
    R c, sn;
    fw_cossin(-p->h_blow / p->h_Ls + (y[2] - s->th_h0), &c, &sn);
    acc[0] = (f->Fc * p->w_rc - (f->Fj + f->Fesc + f->Fr + f->Fscrew) * p->w_rj - p->w_md * p->g +
              f->Tfw) /
             p->w_I;
    acc[1] = ((f->Fj + f->Fr) * p->h_rr - f->Fs * p->h_Ls + (f->Fb * p->h_rt + f->Frail * p->h_Ls) -
              p->h_m * p->g * p->h_rcom * c + f->Tfh) /
             p->h_I;
    acc[2] = (f->Fd + f->Fdr - p->d_m * p->g) / p->d_m;
}

/* ---- static rest: action.c's nested bisection ---- */

static R hammer_residual(vc_fw_action *s, R thw, R thh)
{
    R y[6] = {thw, 0, thh, 0, s->z_d0, 0}, acc[3];
    forces f;
    eval_forces(s, y, 0, 0, 1, &f);
    accelerations(s, y, &f, acc);
    return acc[1];
}

static R bisect_hammer(vc_fw_action *s, R thw)
{
    const vc_fw_action_params *p = &s->p;
    R lo = (p->w_rj * thw - (R)5e-3) / p->h_rr;
    R top = p->rep_free > 0 ? p->rep_free : 0;
    R hi = (p->w_rj * thw + top + (R)1e-3) / p->h_rr;
    for (int it = 0; it < 200 && hi - lo > (R)1e-15; it++) {
        R mid = (R)0.5 * (lo + hi);
        if (!(mid > lo && mid < hi))
            break; /* lo, hi adjacent: the loop could only repeat mid, which 0.5 (lo + hi)
                      returns anyway; in float the 1e-15 width is never reached, and the
                      caps (200 x 200 nested) cost 33 M instructions at init on the M4F */
        if (hammer_residual(s, thw, mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    return (R)0.5 * (lo + hi);
}

static R wippen_residual(vc_fw_action *s, R thw)
{
    R thh = bisect_hammer(s, thw);
    R y[6] = {thw, 0, thh, 0, s->z_d0, 0}, acc[3];
    forces f;
    eval_forces(s, y, 0, 0, 1, &f);
    accelerations(s, y, &f, acc);
    return acc[0];
}

/* The penetration d with K d^p = F (monotone; bisection on [0, 1 m], capped). */
static R felt_compression(const vc_fw_action_params *p, int c, R F)
{
    R lo = 0, hi = 1;
    for (int it = 0; it < 300 && hi - lo > (R)1e-16 * hi; it++) {
        R mid = (R)0.5 * (lo + hi);
        if (!(mid > lo && mid < hi))
            break; /* one ulp wide: as in bisect_hammer */
        if (hc_elastic(p, c, mid) < F)
            lo = mid;
        else
            hi = mid;
    }
    return (R)0.5 * (lo + hi);
}

int vc_fw_action_init(vc_fw_action *s, const vc_fw_action_params *p)
{
    s->p = *p;
    for (int c = 0; c < 6; c++)
        if (p->cp2[c] < 2 || p->cp2[c] > 8 || !(p->cK[c] > 0))
            return -1;
    if (!(p->w_I > 0) || !(p->h_I > 0) || !(p->d_m > 0) || !(p->h_max_s > 0) ||
        !(p->omega_eps > 0) || !(p->trip > 0) || !(p->Lf > 0) || !(p->r_act > 0))
        return -1;
    s->jack_out = s->releasing = s->toe_on = s->bc_armed = s->bc_caught = s->in_string = 0;
    s->bc_X = 0;
    s->lead_s = 0; /* causal unless the caller sets a lead (vc_fw.h) */
    /* far-away stops during the solve (action.c solve_rest) */
    s->th_h0 = 0;
    s->th_hs = 1;
    s->y_lo = 1;
    s->y_ds = 1;
    s->z_d0 = -felt_compression(p, VC_FW_C_DAMPER, p->d_m * p->g);
    R lo = (R)-5e-3 / p->w_rc, hi = 0;
    if (wippen_residual(s, lo) < 0 || wippen_residual(s, hi) > 0)
        return -1;
    for (int it = 0; it < 200 && hi - lo > (R)1e-15; it++) {
        R mid = (R)0.5 * (lo + hi);
        if (!(mid > lo && mid < hi))
            break; /* one ulp wide: as in bisect_hammer */
        if (wippen_residual(s, mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    s->th_w0 = (R)0.5 * (lo + hi);
    s->th_h0 = bisect_hammer(s, s->th_w0);
    R Ls = p->h_Ls;
    s->th_hs = s->th_h0 + p->h_blow / Ls;
    R w_roller = p->h_m * p->g * p->h_rcom / p->h_rr;
    R comp = felt_compression(p, VC_FW_C_JACK, w_roller);
    s->y_lo = p->h_rr * (s->th_h0 + (p->h_blow - p->letoff) / Ls) + comp +
              (1 - U_RELEASE) * p->trip;
    s->y_ds = p->h_rr * (s->th_h0 + (p->h_blow - p->rep_drop) / Ls);
    s->y[0] = s->th_w0;
    s->y[1] = 0;
    s->y[2] = s->th_h0;
    s->y[3] = 0;
    s->y[4] = s->z_d0;
    s->y[5] = 0;
    s->t = 0;
    s->started = 0;
    s->X = s->V = 0;
    forces f;
    eval_forces(s, s->y, 0, 0, 0, &f);
    s->F_front = f.front; /* the action's static weight on the key at rest */
    s->substeps = 0;
    vc_fw_action_events *ev = &s->ev;
    ev->n_trip = ev->n_letoff = ev->n_strike = ev->n_catch = 0;
    ev->t_damper = -1;
    return 0;
}

/* Discrete modes after a sub-step (action.c update_modes and the strike/damper events);
 * returns 1 when a mode changed (the forces are then evaluated again). */
static int update_modes(vc_fw_action *s, const forces *f, R X)
{
    const vc_fw_action_params *p = &s->p;
    vc_fw_action_events *ev = &s->ev;
    int changed = 0;
    R t = s->t;
    if (!s->jack_out && !s->toe_on && f->u > 0) {
        s->toe_on = 1;
        if (ev->n_trip < VC_FW_ACT_MAX_EVENTS)
            ev->t_trip[ev->n_trip++] = t;
    } else if (s->toe_on && (f->u <= 0 || s->jack_out)) {
        s->toe_on = 0;
    }
    if (!s->jack_out && !s->releasing && f->u >= U_RELEASE) {
        s->releasing = 1;
        if (ev->n_letoff < VC_FW_ACT_MAX_EVENTS) {
            ev->t_letoff[ev->n_letoff] = t;
            ev->d_letoff[ev->n_letoff] = f->D;
            ev->v_letoff[ev->n_letoff] = p->h_Ls * s->y[3];
            ev->n_letoff++;
        }
    }
    if (!s->jack_out && s->releasing && f->u < (R)0.5)
        s->releasing = 0;
    if (!s->jack_out && f->u >= 1) {
        s->jack_out = 1;
        s->releasing = 0;
        changed = 1;
    } else if (s->jack_out && f->u <= 0 && f->dj < (R)-0.02 * p->trip) {
        s->jack_out = 0;
        changed = 1;
    }
    R engage = p->bc_engage_frac * p->dip;
    if (!s->bc_armed && X > engage && f->db < 0) {
        s->bc_armed = 1;
        changed = 1;
    } else if (s->bc_armed && !s->bc_caught && X < engage && f->db <= 0) {
        s->bc_armed = 0;
        changed = 1;
    }
    R rt = p->h_rt / p->h_Ls;
    if (s->bc_armed && !s->bc_caught && f->db > 0 && fw_abs(rt * p->h_Ls * s->y[3]) < (R)1e-3) {
        s->bc_caught = 1;
        s->bc_X = X;
        changed = 1;
        if (ev->n_catch < VC_FW_ACT_MAX_EVENTS)
            ev->t_catch[ev->n_catch++] = t;
    } else if (s->bc_caught && (X < s->bc_X - p->bc_release || X < engage)) {
        s->bc_caught = 0;
        changed = 1;
    } else if (s->bc_caught && X > s->bc_X) {
        s->bc_X = X;
    }
    if (!s->in_string && f->ds > 0) {
        s->in_string = 1;
        if (ev->n_strike < VC_FW_ACT_MAX_EVENTS) {
            ev->t_strike[ev->n_strike] = t;
            ev->v_strike[ev->n_strike] = p->h_Ls * s->y[3];
            ev->n_strike++;
        }
    } else if (s->in_string && f->ds <= 0) {
        s->in_string = 0;
    }
    if (ev->t_damper < 0 && f->Fd > (R)0.05 * p->d_m * p->g)
        ev->t_damper = t;
    return changed;
}

vc_fw_real vc_fw_action_step(vc_fw_action *s, vc_fw_real h, vc_fw_real X, vc_fw_real V)
{
    forces f;
    R acc[3];
    R *y = s->y;
    s->t += h;
    /* modes from the state at the start with the key where it is now, then the
     * semi-implicit update: velocities first, positions with the new velocities */
    eval_forces(s, y, X, V, 0, &f);
    if (update_modes(s, &f, X))
        eval_forces(s, y, X, V, 0, &f);
    accelerations(s, y, &f, acc);
    y[1] += h * acc[0];
    y[3] += h * acc[1];
    y[5] += h * acc[2];
    y[0] += h * y[1];
    y[2] += h * y[3];
    y[4] += h * y[5];
    s->X = X;
    s->V = V;
    s->F_front = f.front;
    s->substeps++;
    return f.front;
}

vc_fw_real vc_fw_action_advance(vc_fw_action *s, vc_fw_real t_s, vc_fw_real X, vc_fw_real V,
                                vc_fw_real A)
{
    R t_end = t_s + s->lead_s;
    if (!s->started) {
        /* the first update starts the clock: the action is at rest until then */
        s->started = 1;
        s->t = t_end;
    }
    R span = t_end - s->t;
    if (!(span > 0))
        return s->F_front;
    int n = (int)(span / s->p.h_max_s);
    if ((R)n * s->p.h_max_s < span)
        n++;
    if (n > VC_FW_ACT_MAX_SUB)
        n = VC_FW_ACT_MAX_SUB;
    R h = span / (R)n;
    R t0 = s->t;
    for (int k = 1; k <= n; k++) {
        R dt = t0 + (R)k * h - t_s; /* <= lead_s: from the sample */
        vc_fw_action_step(s, h, X + V * dt + (R)0.5 * A * dt * dt, V + A * dt);
    }
    s->t = t_end;
    return s->F_front;
}

vc_fw_real vc_fw_action_fmod(vc_fw_real t_s, vc_fw_real x_m, vc_fw_real v_m_per_s,
                             vc_fw_real a_m_per_s2, void *user)
{
    vc_fw_action *s = user;
    R k = s->p.Lf / s->p.r_act; /* coil -> front */
    R Ff = vc_fw_action_advance(s, t_s, x_m * k, v_m_per_s * k, a_m_per_s2 * k);
    return Ff * k;
}

vc_fw_real vc_fw_action_hammer_distance(const vc_fw_action *s)
{
    return s->p.h_blow - s->p.h_Ls * (s->y[2] - s->th_h0);
}
