/* vc_fw_action.c - the real-time action model: profiles/action.c's reduced grand action
 * (same state, force laws, discrete modes and rest) in fixed sub-steps, freestanding.
 * Method, step and stability limit: vc_fw.h and docs/haptic.md. */
#include "vc_fw.h"

typedef vc_fw_real R;

#define U_RELEASE ((R)0.85) /* trip fraction where the jack top leaves the roller */
#define I_RELEASE ((R)(1 / (1 - 0.85))) /* 1 / (1 - U_RELEASE): a product, not a vdiv */
#define BC_HOLD_K ((R)2e4)  /* N/m: the caught tail's friction hold (as action.c; its
                              damping critical, s->bc_hold_c, as action.c's) */

/* ---- small maths without libm ---- */


/* Series lengths: the double build's to 1e-16, the float build's to below half a float
 * ulp (exp, FW_EXP_DEG below; |x| < 1/2: x^10/10! = 3e-10), so float runs no term it
 * cannot see. */
#define FW_FLOAT (sizeof(R) < sizeof(double))
#define FW_TRIG_TERMS (FW_FLOAT ? 4 : 6)

/* |x| as the FPU's absolute value (vabs.f32 on the M4F, no branch; the compiler's
 * builtin, not libm): x < 0 ? -x : x differs only at -0, where every use here gives the
 * same result. */
static R fw_abs(R x)
{
    return FW_FLOAT ? (R)__builtin_fabsf((float)x) : (R)__builtin_fabs((double)x);
}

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
/* Float: x = m 2^e from the bits (m in [1/2, 1)), sqrt(m) from the linear first guess
 * 0.41731 + 0.59016 m (relative error < 8e-3 on [1/2, 1]) and two Newton steps
 * (8e-3 -> 3e-5 -> 5e-10, below float's 6e-8), times 2^(e/2), or sqrt(2) 2^((e-1)/2) for
 * an odd e: two divisions instead of six and no scaling loop (Hart et al., Computer
 * Approximations, 1968, 6.1; Newton: Press et al., Numerical Recipes 9.4). */
/* no system header in the firmware (not even stdint.h): a float's bits in an unsigned */
typedef char fw_unsigned_is_32_bits[sizeof(unsigned) == 4 && sizeof(float) == 4 ? 1 : -1];

static R fw_sqrt_float(R x)
{
    unsigned b;
    float f = (float)x;
    __builtin_memcpy(&b, &f, sizeof b);
    int e = (int)((b >> 23) & 0xffu) - 126; /* x = m 2^e */
    if (e <= -125)
        return 0; /* subnormal: a penetration below 1e-38 m */
    unsigned mb = (b & 0x007fffffu) | (126u << 23);
    float m, sc;
    __builtin_memcpy(&m, &mb, sizeof m);
    float g = 0.41731f + 0.59016f * m;
    g = 0.5f * (g + m / g);
    g = 0.5f * (g + m / g);
    if (e & 1) {
        g *= 1.41421356f;
        e--;
    }
    unsigned sb = (unsigned)(e / 2 + 127) << 23;
    __builtin_memcpy(&sc, &sb, sizeof sc);
    return (R)(g * sc);
}

/* sqrt by scaling into [1/4, 4] and six Newton steps (quadratic convergence from
 * (1 + x)/2: relative error 0.25 -> 1e-16; Press et al., Numerical Recipes 9.4); in
 * float, fw_sqrt_float. */
static R fw_sqrt(R x)
{
    if (!(x > 0))
        return 0;
    if (FW_FLOAT)
        return fw_sqrt_float(x);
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


/* 2^k for 0 <= k <= 60, from the bits (float: 8-bit exponent, bias 127; double: 11-bit,
 * bias 1023; IEEE 754-2008, 3.4). */
typedef char fw_ull_is_64_bits[sizeof(unsigned long long) == 8 && sizeof(double) == 8 ? 1 : -1];

static R fw_pow2i(int k)
{
    if (FW_FLOAT) {
        unsigned b = (unsigned)(k + 127) << 23;
        float f;
        __builtin_memcpy(&f, &b, sizeof f);
        return (R)f;
    }
    unsigned long long b = (unsigned long long)(k + 1023) << 52;
    double d;
    __builtin_memcpy(&d, &b, sizeof d);
    return (R)d;
}

/* exp(y) for 0 <= y <= 40: y = k ln2 + r with |r| <= ln2/2 (ln2 in two parts, the first
 * exact in k ln2_hi for the k here: Cody & Waite, Software Manual for the Elementary
 * Functions, 1980, 6; Muller, Elementary Functions, 2006, 11.2), exp(r) by its Taylor
 * polynomial in Horner form to r^7 in float (r^8/8! = 5e-9 relative, below half a float
 * ulp) and r^13 in double (r^14/14! = 4e-18), times 2^k from the bits: no loop that
 * depends on y (the halving and squaring it replaces took up to 6 + 6 steps; the
 * stepper's worst update on the M4F, docs/firmware.md). */
#define FW_EXP_DEG (FW_FLOAT ? 7 : 13)

static R fw_exp_pos(R y)
{
    static const R inv_fact[14] = {1.0,
                                   1.0,
                                   1.0 / 2,
                                   1.0 / 6,
                                   1.0 / 24,
                                   1.0 / 120,
                                   1.0 / 720,
                                   1.0 / 5040,
                                   1.0 / 40320,
                                   1.0 / 362880,
                                   1.0 / 3628800,
                                   1.0 / 39916800,
                                   1.0 / 479001600,
                                   1.0 / 6227020800.0};
    /* ln2 = ln2_hi + ln2_lo: float's hi has 16 significant bits, double's 32 */
    const R ln2_hi = FW_FLOAT ? (R)0.693145751953125 : (R)6.93147180369123816490e-01;
    const R ln2_lo = FW_FLOAT ? (R)1.428606820309417e-06 : (R)1.90821492927058770002e-10;
    int k = (int)(y * (R)1.4426950408889634 + (R)0.5);
    R r = (y - (R)k * ln2_hi) - (R)k * ln2_lo;
    R p = inv_fact[FW_EXP_DEG];
    for (int n = FW_EXP_DEG - 1; n >= 0; n--)
        p = p * r + inv_fact[n];
    return p * fw_pow2i(k);
}

/* tanh(x) = sign(x) (1 - 2 / (exp(2|x|) + 1)); |x| >= 19: tanh = +-1 to 1e-16, and in
 * float from 9.5 (1 - tanh = 2 e^-19 = 1.1e-8, below half an ulp of 1). */
static R fw_tanh(R x)
{
    R a = fw_abs(x);
    R t = a >= (FW_FLOAT ? (R)9.5 : 19) ? 1 : 1 - 2 / (fw_exp_pos(2 * a) + 1);
    return x < 0 ? -t : t;
}

/* cos and sin by Taylor series to x^13 (|x| < 1 rad: error < 1e-11; the hammer angle
 * stays within 0.5 rad, error < 1e-16), in Horner form in x^2 (Knuth, TAOCP 2, 4.6.4):
 * the coefficients (-1)^n / (2n)! and (-1)^n / (2n + 1)! precomputed (no division). */
static void fw_cossin(R x, R *c, R *s)
{
    static const R cc[7] = {1.0,         -1.0 / 2,      1.0 / 24,         -1.0 / 720,
                            1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600};
    static const R cs[7] = {1.0,          -1.0 / 6,        1.0 / 120,          -1.0 / 5040,
                            1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800.0};
    R x2 = x * x, pc = cc[FW_TRIG_TERMS], ps = cs[FW_TRIG_TERMS];
    for (int n = FW_TRIG_TERMS - 1; n >= 0; n--) {
        pc = pc * x2 + cc[n];
        ps = ps * x2 + cs[n];
    }
    *c = pc;
    *s = ps * x;
}

/* Hunt-Crossley contact K d^p (1 + 1.5 alpha d'), clipped at >= 0 (action.c), with its
 * partial derivatives: *k = dF/dd = p K d^(p-1) (1 + 1.5 alpha d'),
 * *c = dF/dd' = 1.5 alpha K d^p (both 0 where the law is clipped); one square root. The
 * products of constants (1.5 alpha, p K, 1.5 alpha K) from vc_fw_action_init, in the
 * order the expressions would form them, so the result is the same to the bit. */
static inline R hc_d_el(const vc_fw_action *s, int c, R d, R dd, R *k, R *cd, R *el)
{
    if (d <= 0) {
        *k = *cd = *el = 0;
        return 0;
    }
    int n = s->c_n[c]; /* d^(p-1) = d^n (sqrt d if p2 is odd); 1 d = d exactly */
    R pw1 = n > 0 ? d : 1;
    for (int i = 1; i < n; i++)
        pw1 *= d;
    if (s->p.cp2[c] & 1)
        pw1 *= fw_sqrt(d);
    R pw = pw1 * d, damp = 1 + s->c_a15[c] * dd;
    R e = s->p.cK[c] * pw; /* the elastic part K d^p, unclipped */
    R f = e * damp;
    *el = e;
    if (!(f > 0)) {
        *k = *cd = 0;
        return 0;
    }
    *k = s->c_pk[c] * pw1 * damp;
    *cd = s->c_a15k[c] * pw;
    return f;
}

static R hc_d(const vc_fw_action *s, int c, R d, R dd, R *k, R *cd)
{
    R el;
    return hc_d_el(s, c, d, dd, k, cd, &el);
}

/* hc_d's constants (1.5 alpha, p K = (p2 / 2) K, 1.5 alpha K) per contact, and the
 * weights' torques. */
static void hc_constants(vc_fw_action *s)
{
    for (int c = 0; c < 6; c++) {
        s->c_a15[c] = (R)1.5 * s->p.calpha[c];
        s->c_pk[c] = (R)0.5 * (R)s->p.cp2[c] * s->p.cK[c];
        s->c_a15k[c] = (R)1.5 * s->p.calpha[c] * s->p.cK[c];
        s->c_n[c] = s->p.cp2[c] / 2 - 1;
    }
    /* the weights in the torques, formed as their expressions formed them (to the bit) */
    const vc_fw_action_params *p = &s->p;
    s->g_w = p->w_md * p->g;
    s->g_h = p->h_m * p->g * p->h_rcom;
    s->g_d = p->d_m * p->g;
    s->g_dlift = (R)0.05 * p->d_m * p->g;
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

/* ---- forces: profiles/action.c eval_forces, term for term, with their Jacobian ----
 *
 * Q = (Q_w, Q_h) are the torques on wippen and hammer, Q_d the force on the damper. A
 * contact whose penetration is d = g . (theta_w, theta_h) + key terms and whose force F
 * acts on the bodies as F n contributes n (dF/dd) g^T to dQ/dtheta and n (dF/dd') g^T
 * to dQ/domega (jac_add); the flange friction -T tanh(omega / eps) adds -T (1 - tanh^2)
 * / eps on the diagonal of dQ/domega. Only what is stiff is kept (contacts, friction);
 * the slow terms (gravity's cos, the escapement ramps' own slopes) are left out, which
 * the linearly implicit step allows (a W-method: docs/haptic.md). */

typedef struct {
    R Fc, Fj, Fesc, Fr, Fscrew, Fs, Fb, Fd, Fdr, Frail, Tfw, Tfh;
    R dj, ds, db, u, D;
    R Jq[2][2], Jv[2][2]; /* dQ/dtheta, dQ/domega (wippen, hammer) */
    R jd_q, jd_v;         /* dQ_d/dz, dQ_d/dv of the damper */
    R kc, cc, kb, cb, kd, cd; /* dF/dd, dF/dd' of capstan, backcheck, damper lift */
} forces;

static inline void jac_add(forces *f, R n0, R n1, R g0, R g1, R k, R c)
{
    if (k == 0 && c == 0)
        return; /* a contact that is open (most of them, most of the time) */
    f->Jq[0][0] += n0 * k * g0;
    f->Jq[0][1] += n0 * k * g1;
    f->Jq[1][0] += n1 * k * g0;
    f->Jq[1][1] += n1 * k * g1;
    f->Jv[0][0] += n0 * c * g0;
    f->Jv[0][1] += n0 * c * g1;
    f->Jv[1][0] += n1 * c * g0;
    f->Jv[1][1] += n1 * c * g1;
}

/* jac_add for a contact on the wippen alone (n = (n0, 0), g = (g0, 0)) and on the hammer
 * alone (n = (0, n1), g = (0, g1)): the other three entries would only add +-0, so the
 * sums are the same to the bit at a third of the cost (the stepper's worst update on the
 * M4F, docs/firmware.md). */
static inline void jac_add_w(forces *f, R n0, R g0, R k, R c)
{
    if (k == 0 && c == 0)
        return;
    f->Jq[0][0] += n0 * k * g0;
    f->Jv[0][0] += n0 * c * g0;
}

static inline void jac_add_h(forces *f, R n1, R g1, R k, R c)
{
    if (k == 0 && c == 0)
        return;
    f->Jq[1][1] += n1 * k * g1;
    f->Jv[1][1] += n1 * c * g1;
}

/* Capstan, jack with the escapement, repetition lever and drop screw. */
static void eval_wippen_side(const vc_fw_action *s, const R y[6], R X, R V, forces *f)
{
    const vc_fw_action_params *p = &s->p;
    R thw = y[0], ww = y[1], thh = y[2], wh = y[3], k, c;
    R rj = p->w_rj, rr = p->h_rr;

    R dc = s->rc * X - p->w_rc * thw;
    R dcd = s->rc * V - p->w_rc * ww;
    f->Fc = hc_d(s, VC_FW_C_CAP, dc, dcd, &f->kc, &f->cc);
    jac_add_w(f, p->w_rc, -p->w_rc, f->kc, f->cc);

    R yj = rj * thw, yr = rr * thh;
    f->dj = yj - yr;
    R djd = rj * ww - rr * wh;
    f->u = (yj - s->y_lo + p->trip) * s->itrip;
    R e = s->jack_out ? 0 : 1 - smoothstep((f->u - U_RELEASE) * I_RELEASE);
    /* the jack out (e = 0): no law to evaluate, and 0 times it was +0 (the law >= 0) */
    f->Fj = k = c = 0;
    if (e != 0)
        f->Fj = e * hc_d(s, VC_FW_C_JACK, f->dj, djd, &k, &c);
    R b = smoothstep(4 * f->u);
    R esc = (f->u > 0 && f->u < 1 && !s->jack_out) ? p->esc_friction * b : 0;
    f->Fesc = esc * f->Fj;
    jac_add(f, -(1 + esc) * rj, rr, rj, -rr, e * k, e * c);

    R yfree = yj + p->rep_free;
    int below = yfree < s->y_ds;
    R ylim = below ? yfree : s->y_ds;
    R pen = ylim - yr;
    f->Fr = 0;
    f->Fscrew = 0;
    R comp_r = yfree - yr, kr = 0, cr = 0, g0r = below ? rj : 0;
    if (pen > 0) {
        R pend = (below ? rj * ww : 0) - rr * wh;
        R spring = comp_r > 0 ? p->rep_preload + p->rep_k * comp_r : 0;
        /* the felt's elastic part from the same evaluation (one square root, not two) */
        R elastic, fd = hc_d_el(s, VC_FW_C_JACK, pen, pend, &kr, &cr, &elastic);
        R felt = elastic < spring ? fd : spring;
        if (felt < spring) {
            f->Fr = felt;
        } else {
            f->Fr = spring; /* the lever follows the roller: its spring, on comp_r */
            kr = p->rep_k;
            cr = 0;
            g0r = rj;
        }
    }
    R ks = 0, sc = 0;
    if (!below) {
        R cs = yfree - s->y_ds;
        R felt, c2, sfelt = hc_d_el(s, VC_FW_C_JACK, cs, 0, &ks, &c2, &felt);
        R spring = p->rep_preload + p->rep_k * cs;
        if (felt < spring) {
            sc = sfelt; /* d' = 0: the law is its elastic part */
        } else {
            sc = spring;
            ks = p->rep_k;
        }
        f->Fscrew = sc > f->Fr ? sc - f->Fr : 0;
    }
    if (f->Fscrew > 0) {
        /* the lever on the drop screw: the wippen carries sc (on its own rise), the
         * hammer the felt on the roller */
        jac_add_h(f, rr, -rr, kr, cr);
        jac_add_w(f, -rj, rj, ks, 0);
    } else {
        jac_add(f, -rj, rr, g0r, -rr, kr, cr);
    }
}

/* String, rest rail, backcheck (and its friction hold on a caught tail). */
static void eval_hammer_side(const vc_fw_action *s, const R y[6], R X, R V, forces *f)
{
    const vc_fw_action_params *p = &s->p;
    R thh = y[2], wh = y[3], k, c;
    R Ls = p->h_Ls;
    f->ds = Ls * (thh - s->th_hs);
    f->Fs = hc_d(s, VC_FW_C_STRING, f->ds, Ls * wh, &k, &c);
    jac_add_h(f, -Ls, Ls, k, c);
    f->D = p->h_blow - Ls * (thh - s->th_h0);
    R drail = f->D - p->h_blow - p->rail_gap;
    f->Frail = hc_d(s, VC_FW_C_RAIL, drail, -Ls * wh, &k, &c);
    jac_add_h(f, Ls, -Ls, k, c);

    R Dc = p->bc_check + p->bc_gain * (p->dip - X);
    R rt = s->rt;
    f->db = rt * (f->D - Dc);
    R dbd = rt * (-Ls * wh + p->bc_gain * V);
    f->Fb = 0;
    k = c = 0;
    if (s->bc_armed)
        f->Fb = hc_d(s, VC_FW_C_BC, f->db, dbd, &k, &c);
    if (s->bc_caught && f->db < 0) {
        R ten = -BC_HOLD_K * f->db - s->bc_hold_c * dbd;
        k = BC_HOLD_K;
        c = s->bc_hold_c;
        if (ten < 0)
            ten = k = c = 0;
        if (ten > p->bc_hold) {
            ten = p->bc_hold;
            k = c = 0;
        }
        f->Fb = -ten;
    }
    jac_add_h(f, p->h_rt, -p->h_rt, k, c);
    f->kb = k;
    f->cb = c;
}

static inline __attribute__((always_inline)) void eval_forces(const vc_fw_action *s, const R y[6],
                                                               R X, R V, int no_key, forces *f)
{
    const vc_fw_action_params *p = &s->p;
    if (no_key) {
        X = 0;
        V = 0;
    }
    for (int i = 0; i < 2; i++)
        f->Jq[i][0] = f->Jq[i][1] = f->Jv[i][0] = f->Jv[i][1] = 0;
    eval_wippen_side(s, y, X, V, f);
    eval_hammer_side(s, y, X, V, f);

    R zd = y[4], vd = y[5], k, c, k2, c2;
    R rd = s->rd;
    R dd = rd * (X - p->d_engage) - zd;
    f->Fd = hc_d(s, VC_FW_C_DAMPER, dd, rd * V - vd, &k, &c);
    f->Fdr = hc_d(s, VC_FW_C_DAMPER, -zd, -vd, &k2, &c2);
    f->kd = k;
    f->cd = c;
    f->jd_q = -(k + k2);
    f->jd_v = -(c + c2);

    R iw = s->ieps;
    R tw = fw_tanh(y[1] * iw), th = fw_tanh(y[3] * iw);
    f->Tfw = -p->w_Tf * tw;
    f->Tfh = -p->h_Tf * th;
    f->Jv[0][0] -= p->w_Tf * (1 - tw * tw) * iw;
    f->Jv[1][1] -= p->h_Tf * (1 - th * th) * iw;
}

/* The action's force at the key front by virtual work (action.c); the steps take it from
 * front_after instead. */
static R front_force(const vc_fw_action *s, const forces *f)
{
    return f->Fc * s->rc + f->Fb * s->p.bc_gain * s->rt + f->Fd * s->rd;
}

/* Torques on wippen and hammer, force on the damper (the right-hand sides of the
 * equations of motion in action.c's header, before the division by the inertias). */
static inline __attribute__((always_inline)) void torques(const vc_fw_action *s, const R y[6],
                                                           const forces *f, R Q[3])
{
    const vc_fw_action_params *p = &s->p;
    R c, sn;
    fw_cossin(s->phi0 + (y[2] - s->th_h0), &c, &sn);
    Q[0] = f->Fc * p->w_rc - (f->Fj + f->Fesc + f->Fr + f->Fscrew) * p->w_rj - s->g_w + f->Tfw;
    Q[1] = (f->Fj + f->Fr) * p->h_rr - f->Fs * p->h_Ls + (f->Fb * p->h_rt + f->Frail * p->h_Ls) -
           s->g_h * c + f->Tfh;
    Q[2] = f->Fd + f->Fdr - s->g_d;
}

static void accelerations(const vc_fw_action *s, const R y[6], const forces *f, R acc[3])
{
    torques(s, y, f, acc);
    acc[0] /= s->p.w_I;
    acc[1] /= s->p.h_I;
    acc[2] /= s->p.d_m;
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

/* When a quantity at value x, moving at rate r, crossed its threshold 0 before the
 * state's time t0: linear interpolation, within the last step h (the stepper's steps
 * are longer than the events' resolution asked of it, docs/haptic.md). */
static R crossed_at(R t0, R h, R x, R r)
{
    if (!(r * x > 0))
        return t0;
    R back = x / r;
    return back < h ? t0 - back : t0 - h;
}

/* ---- Stein's Prellzungenmechanik: profiles/action_pzm.c's model, term for term ----
 *
 * One state, the hammer's rotation theta about the Kapsel (from rest, head rising) and
 * its rate omega (y[0], y[1]); the Kapsel rides on the key, z_k = (r_k / L_f) X. The
 * torque Q about the Kapsel and its derivatives dQ/dtheta, dQ/domega are assembled as
 * the grand's (jac_add's rule, here 1x1): each contact n k g with g = n = the contact's
 * arm, the three regularised frictions (Kapsel, lip, pawl face) on dQ/domega. */

typedef struct {
    R zk, vk, ak, s, dp, D, c_phi, s_phi;
    R Fp, Fv, Ffv, Fl, Fs, Tf;
    R Q, Jq, Jv;
} pforces;

static void pzm_pawl(const vc_fw_action *s, R th, R w, pforces *f)
{
    const vc_fw_action_params *p = &s->p;
    R rb = p->pz_rb, ce = p->pz_ce, iv = s->ieps / p->h_Ls, k, c;
    f->s = p->pz_overhang - ce * th;
    f->dp = f->zk - rb * th - p->pz_gap;
    R sd = -ce * w, dpd = f->vk - rb * w;
    f->Fp = f->Fv = f->Ffv = 0;
    if (!s->pz_front) {
        /* the beak under the lip: the rounded corner's factor, friction along the lip */
        R e = smoothstep(f->s / p->pz_edge);
        f->Fp = e * hc_d(s, VC_FW_P_LIP, f->dp, dpd, &k, &c);
        f->Jq -= rb * rb * e * k;
        f->Jv -= rb * rb * e * c;
        R t = fw_tanh(ce * w * iv);
        f->Q -= p->pz_mu * f->Fp * ce * t;
        f->Jv -= p->pz_mu * f->Fp * ce * ce * iv * (1 - t * t);
        f->Q += f->Fp * rb;
    } else if (f->s > 0) {
        /* past the corner: the pawl's face, yielding on its spring */
        R e = smoothstep(f->dp / p->pz_edge);
        R hcv = hc_d(s, VC_FW_P_LIP, f->s, sd, &k, &c);
        R spring = p->pz_preload + p->pz_k * f->s;
        if (!(hcv < spring)) {
            hcv = spring;
            k = p->pz_k;
            c = 0;
        }
        f->Fv = e * hcv;
        f->Jq -= ce * ce * e * k;
        f->Jv -= ce * ce * e * c;
        R t = fw_tanh(dpd * iv);
        f->Ffv = -p->pz_mu * f->Fv * t;
        f->Jv -= p->pz_mu * f->Fv * rb * rb * iv * (1 - t * t);
        f->Q += f->Fv * ce - f->Ffv * rb;
    }
}

static void pzm_forces(const vc_fw_action *s, R th, R w, R X, R V, R A, pforces *f)
{
    const vc_fw_action_params *p = &s->p;
    R Ls = p->h_Ls, rl = p->pz_rl, k, c;
    f->zk = s->rc * X;
    f->vk = s->rc * V;
    f->ak = s->rc * A;
    f->Q = f->Jq = f->Jv = 0;
    pzm_pawl(s, th, w, f);
    R dl = s->pz_c0 - f->zk - rl * th;
    f->Fl = hc_d(s, VC_FW_P_LOOP, dl, -f->vk - rl * w, &k, &c);
    f->Jq -= rl * rl * k;
    f->Jv -= rl * rl * c;
    f->D = p->h_blow - f->zk - Ls * th;
    f->Fs = hc_d(s, VC_FW_C_STRING, -f->D, f->vk + Ls * w, &k, &c);
    f->Jq -= Ls * Ls * k;
    f->Jv -= Ls * Ls * c;
    /* the Kapsel's friction, on the rotation relative to the key (which turns by -X/L_f) */
    R t = fw_tanh((w + V * s->rd) * s->ieps);
    f->Tf = -p->h_Tf * t;
    f->Jv -= p->h_Tf * (1 - t * t) * s->ieps;
    fw_cossin(s->phi0 + th, &f->c_phi, &f->s_phi);
    f->Q += f->Fl * rl - f->Fs * Ls - p->h_m * p->h_rcom * (p->g + f->ak) * f->c_phi + f->Tf;
}

/* The action's force at the key front (action_pzm.c front_force): the Kapsel's vertical
 * force on the hammer by virtual work, with the hammer's acceleration wd. */
static R pzm_front(const vc_fw_action *s, R w, const pforces *f, R wd)
{
    const vc_fw_action_params *p = &s->p;
    R d = p->h_rcom;
    R P = p->h_m * (f->ak + d * (f->c_phi * wd - f->s_phi * w * w)) + p->h_m * p->g - f->Fl +
          f->Fs + f->Fp - f->Ffv;
    return P * s->rc - f->Tf * s->rd;
}

/* The beak's side of the lip and the events (action_pzm.c pzm_after_step); 1 when the
 * side changed. */
static int pzm_modes(vc_fw_action *s, const pforces *f, R w, R h)
{
    vc_fw_action_events *ev = &s->ev;
    R t = s->t - h, v_head = f->vk + s->p.h_Ls * w;
    int changed = 0;
    if (!s->pz_front && f->s <= 0 && f->dp > 0) {
        s->pz_front = 1;
        changed = 1;
        if (ev->n_letoff < VC_FW_ACT_MAX_EVENTS) {
            ev->t_letoff[ev->n_letoff] = crossed_at(t, h, -f->s, s->p.pz_ce * w);
            ev->d_letoff[ev->n_letoff] = f->D;
            ev->v_letoff[ev->n_letoff] = v_head;
            ev->n_letoff++;
        }
    } else if (s->pz_front && f->s > 0 && f->dp <= 0) {
        s->pz_front = 0;
        changed = 1;
    }
    int in = f->D < 0;
    if (!s->in_string && in && ev->n_strike < VC_FW_ACT_MAX_EVENTS) {
        ev->t_strike[ev->n_strike] = crossed_at(t, h, -f->D, v_head);
        ev->v_strike[ev->n_strike] = v_head;
        ev->n_strike++;
    }
    s->in_string = in;
    return changed;
}

/* One step of the PZM: the grand's scheme with one degree of freedom; the key's
 * acceleration from its speed over the step (the quadratic's A, exactly, in advance).
 * The force at the end (a third evaluation of the forces) only when `front` asks: the
 * state does not depend on it, and an update needs it after its last step only. */
static void pzm_step(vc_fw_action *s, R h, R X, R V, int front)
{
    const vc_fw_action_params *p = &s->p;
    R *y = s->y;
    int imp = p->implicit != 0;
    R A = (V - s->V) / h;
    R Xm = imp ? (R)0.5 * (s->X + X) : X, Vm = imp ? (R)0.5 * (s->V + V) : V;
    pforces f;
    pzm_forces(s, y[0], y[1], Xm, Vm, A, &f);
    if (pzm_modes(s, &f, y[1], h))
        pzm_forces(s, y[0], y[1], Xm, Vm, A, &f);
    R hv = imp ? h : 0, hq = imp ? (R)0.5 * h : 0, th = imp ? (R)0.5 : 1;
    R dw = h * (f.Q + hq * f.Jq * y[1]) / (p->h_I - hv * f.Jv - hq * hq * f.Jq);
    y[0] += h * (y[1] + th * dw);
    y[1] += dw;
    if (front) {
        pzm_forces(s, y[0], y[1], X, V, A, &f);
        s->F_front = pzm_front(s, y[1], &f, f.Q / p->h_I);
    }
}

static int pzm_init(vc_fw_action *s, const vc_fw_action_params *p)
{
    const int used[3] = {VC_FW_P_LIP, VC_FW_P_LOOP, VC_FW_C_STRING};
    for (int i = 0; i < 3; i++)
        if (p->cp2[used[i]] < 2 || p->cp2[used[i]] > 8 || !(p->cK[used[i]] > 0))
            return -1;
    if (!(p->pz_rl > 0) || !(p->pz_edge > 0) || !(p->pz_rk > 0))
        return -1;
    s->rc = p->pz_rk / p->Lf; /* the Kapsel's rise per front dip */
    s->rd = 1 / p->Lf;
    /* rest: the loop carries the hammer's weight moment (key up, beak clear of the lip) */
    R c, sn;
    fw_cossin(s->phi0, &c, &sn);
    s->pz_c0 = felt_compression(p, VC_FW_P_LOOP, p->h_m * p->g * p->h_rcom * c / p->pz_rl);
    s->pz_front = p->pz_overhang > 0 ? 0 : 1;
    s->pz_lip_on = 0;
    for (int i = 0; i < 6; i++)
        s->y[i] = 0;
    pforces f;
    pzm_forces(s, 0, 0, 0, 0, 0, &f);
    s->F_front = pzm_front(s, 0, &f, f.Q / p->h_I);
    return 0;
}

static void events_clear(vc_fw_action *s)
{
    vc_fw_action_events *ev = &s->ev;
    ev->n_trip = ev->n_letoff = ev->n_strike = ev->n_catch = 0;
    ev->t_damper = -1;
}

int vc_fw_action_init(vc_fw_action *s, const vc_fw_action_params *p)
{
    s->p = *p;
    hc_constants(s);
    if (p->kind == VC_FW_ACTION_PZM) {
        if (!(p->h_I > 0) || !(p->h_max_s > 0) || !(p->omega_eps > 0) || !(p->Lf > 0) ||
            !(p->r_act > 0) || !(p->h_Ls > 0))
            return -1;
        s->jack_out = s->releasing = s->toe_on = s->bc_armed = s->bc_caught = s->in_string = 0;
        s->ieps = 1 / p->omega_eps;
        s->phi0 = -p->h_blow / p->h_Ls;
        s->lead_s = 0;
        s->t = 0;
        s->started = 0;
        s->X = s->V = 0;
        s->substeps = 0;
        events_clear(s);
        return pzm_init(s, p);
    }
    if (p->kind != VC_FW_ACTION_GRAND)
        return -1;
    for (int c = 0; c < 6; c++)
        if (p->cp2[c] < 2 || p->cp2[c] > 8 || !(p->cK[c] > 0))
            return -1;
    if (!(p->w_I > 0) || !(p->h_I > 0) || !(p->d_m > 0) || !(p->h_max_s > 0) ||
        !(p->omega_eps > 0) || !(p->trip > 0) || !(p->Lf > 0) || !(p->r_act > 0))
        return -1;
    /* ratios and reciprocals the step uses (no division there but the solve's) */
    s->rc = p->r_cap / p->Lf;
    s->rd = p->d_arm / p->Lf;
    s->rt = p->h_rt / p->h_Ls;
    s->itrip = 1 / p->trip;
    s->ieps = 1 / p->omega_eps;
    s->phi0 = -p->h_blow / p->h_Ls;
    s->jack_out = s->releasing = s->toe_on = s->bc_armed = s->bc_caught = s->in_string = 0;
    s->bc_X = 0;
    s->wh_prev = 0;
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
    /* the hold critically damped on the hammer's inertia at the tail (action.c) */
    s->bc_hold_c = 2 * fw_sqrt(BC_HOLD_K * p->h_I) / p->h_rt;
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
    s->key_e = s->key_ve = s->key_ff = 0;
    forces f;
    eval_forces(s, s->y, 0, 0, 0, &f);
    s->F_front = front_force(s, &f); /* the action's static weight on the key at rest */
    s->key_mA = 0;
    s->substeps = 0;
    events_clear(s);
    return 0;
}

/* Discrete modes after a sub-step (action.c update_modes and the strike/damper events);
 * returns 1 when a mode changed (the forces are then evaluated again). */
/* always inlined: with key_step a second caller, GCC stopped inlining it into
 * action_step (the grand's worst update on the M4F 18 040 -> 18 640 instructions) */
static inline __attribute__((always_inline)) int update_modes(vc_fw_action *s, const forces *f,
                                                              R X, R h)
{
    const vc_fw_action_params *p = &s->p;
    vc_fw_action_events *ev = &s->ev;
    int changed = 0;
    R t = s->t - h; /* the state's time (s->t is already the step's end) */
    R du = p->w_rj * s->y[1] * s->itrip; /* rate of the trip fraction u */
    if (!s->jack_out && !s->toe_on && f->u > 0) {
        s->toe_on = 1;
        if (ev->n_trip < VC_FW_ACT_MAX_EVENTS)
            ev->t_trip[ev->n_trip++] = crossed_at(t, h, f->u, du);
    } else if (s->toe_on && (f->u <= 0 || s->jack_out)) {
        s->toe_on = 0;
    }
    if (!s->jack_out && !s->releasing && f->u >= U_RELEASE) {
        s->releasing = 1;
        if (ev->n_letoff < VC_FW_ACT_MAX_EVENTS) {
            ev->t_letoff[ev->n_letoff] = crossed_at(t, h, f->u - U_RELEASE, du);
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
    R rt = s->rt;
    /* caught when the tail comes to rest on the leather: its speed below 1 mm/s (as
     * action.c, whose steps resolve the bounce) or, with steps longer than the bounce,
     * its rate changing sign in contact (it stopped within the last step) */
    R wh = s->y[3];
    int flipped = (wh > 0) != (s->wh_prev > 0);
    s->wh_prev = wh;
    if (s->bc_armed && !s->bc_caught && f->db > 0 &&
        (flipped || fw_abs(rt * p->h_Ls * wh) < (R)1e-3)) {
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
            ev->t_strike[ev->n_strike] = crossed_at(t, h, f->ds, p->h_Ls * s->y[3]);
            ev->v_strike[ev->n_strike] = p->h_Ls * s->y[3];
            ev->n_strike++;
        }
    } else if (s->in_string && f->ds <= 0) {
        s->in_string = 0;
    }
    if (ev->t_damper < 0 && f->Fd > s->g_dlift)
        ev->t_damper = t;
    return changed;
}

/* The key-front force at the end of a step, from the one at its middle by the same
 * linearisation as the step: F + k (g.dq + g_X dX) + c (g.dv + g_X dV) per contact
 * (dX, dV: the key from the middle to the end), clipped as its law. */
static R front_after(const vc_fw_action *s, const forces *f, const R dq[3], const R dv[3],
                     R dX, R dV)
{
    const vc_fw_action_params *p = &s->p;
    R rt = s->rt, rd = s->rd, rc = s->rc;
    R rb = rt * p->bc_gain;
    R Fc = f->Fc + f->kc * (rc * dX - p->w_rc * dq[0]) + f->cc * (rc * dV - p->w_rc * dv[0]);
    R Fb = f->Fb + f->kb * (rb * dX - p->h_rt * dq[1]) + f->cb * (rb * dV - p->h_rt * dv[1]);
    R Fd = f->Fd + f->kd * (rd * dX - dq[2]) + f->cd * (rd * dV - dv[2]);
    if (f->Fc > 0 && Fc < 0)
        Fc = 0;
    if (f->Fb > 0 && Fb < 0)
        Fb = 0;
    if (f->Fd > 0 && Fd < 0)
        Fd = 0;
    return Fc * rc + Fb * rb + Fd * rd;
}

/* One step with the model's key inside the solve (key_m > 0; vc_fw.h): the unknowns
 * (omega_w, omega_h, v_d) of action_step and the key's deviation rate v_e, the model key
 * at the quadratic's middle plus its deviation e. The key's row is the coupling and the
 * front force's linearisation, F_front = F_c r_c + F_b r_b + F_d r_d (front_force) with
 * each contact's dF/dd and dF/dd' and its arms (eval_forces); by jac_add's rule its
 * off-diagonal entries are the columns' transposes (a symmetric stiffness, so the step's
 * passivity argument of docs/haptic.md, "Stepper", holds for the extra unknown). The 4x4
 * system is solved by the Schur complement on v_e, B the (wippen, hammer, damper) block
 * of action_step and b its key column:
 *   (a_ee - b^T B^-1 b) dv_e = r_e - b^T B^-1 r,  dv = B^-1 (r - b dv_e)
 * (Golub & Van Loan, Matrix Computations, 4th ed., 2013, 3.2.10). The force rendered is
 * the coupling's on the real key less key_m A: F_front + key_m e'' (vc_fw.h). */
static __attribute__((noinline, cold)) void key_step(vc_fw_action *s, R h, R X, R V, int front)
{
    const vc_fw_action_params *p = &s->p;
    s->t += h;
    R Xm = (R)0.5 * (s->X + X), Vm = (R)0.5 * (s->V + V);
    forces f;
    R Q[3], *y = s->y, e = s->key_e, ve = s->key_ve;
    R Xk = Xm + e, Vk = Vm + ve;
    eval_forces(s, y, Xk, Vk, 0, &f);
    if (update_modes(s, &f, Xk, h))
        eval_forces(s, y, Xk, Vk, 0, &f);
    torques(s, y, &f, Q);
    R rc = s->rc, rd = s->rd, rb = s->rt * p->bc_gain;
    R hq = (R)0.5 * h, hq2 = hq * hq;
    /* the key's Jacobian: dQ_i/dX (= dF_e/dq_i), dF_e/de */
    R gq[3] = {p->w_rc * f.kc * rc, p->h_rt * f.kb * rb, f.kd * rd};
    R gv[3] = {p->w_rc * f.cc * rc, p->h_rt * f.cb * rb, f.cd * rd};
    R jee_q = -(f.kc * rc * rc + f.kb * rb * rb + f.kd * rd * rd) - p->key_k;
    R jee_v = -(f.cc * rc * rc + f.cb * rb * rb + f.cd * rd * rd) - p->key_c;
    R a00 = p->w_I - h * f.Jv[0][0] - hq2 * f.Jq[0][0];
    R a01 = -h * f.Jv[0][1] - hq2 * f.Jq[0][1];
    R a10 = -h * f.Jv[1][0] - hq2 * f.Jq[1][0];
    R a11 = p->h_I - h * f.Jv[1][1] - hq2 * f.Jq[1][1];
    R ad = p->d_m - h * f.jd_v - hq2 * f.jd_q;
    R b[3], r[4];
    for (int i = 0; i < 3; i++)
        b[i] = -h * gv[i] - hq2 * gq[i];
    R aee = p->key_m - h * jee_v - hq2 * jee_q;
    R Fe = -front_force(s, &f) - s->key_mA - p->key_k * e - p->key_c * ve;
    r[0] = h * (Q[0] + hq * (f.Jq[0][0] * y[1] + f.Jq[0][1] * y[3] + gq[0] * ve));
    r[1] = h * (Q[1] + hq * (f.Jq[1][0] * y[1] + f.Jq[1][1] * y[3] + gq[1] * ve));
    r[2] = h * (Q[2] + hq * (f.jd_q * y[5] + gq[2] * ve));
    r[3] = h * (Fe + hq * (gq[0] * y[1] + gq[1] * y[3] + gq[2] * y[5] + jee_q * ve));
    /* B^-1 r and B^-1 b (the damper's row apart, as action_step's) */
    R det = a00 * a11 - a01 * a10, idet = 1 / det, iad = 1 / ad;
    R ur[3], ub[3];
    ur[0] = (a11 * r[0] - a01 * r[1]) * idet;
    ur[1] = (a00 * r[1] - a10 * r[0]) * idet;
    ur[2] = r[2] * iad;
    ub[0] = (a11 * b[0] - a01 * b[1]) * idet;
    ub[1] = (a00 * b[1] - a10 * b[0]) * idet;
    ub[2] = b[2] * iad;
    R S = aee - (b[0] * ub[0] + b[1] * ub[1] + b[2] * ub[2]);
    R dve = (r[3] - (b[0] * ur[0] + b[1] * ur[1] + b[2] * ur[2])) / S;
    R dv[3], dq[3];
    for (int i = 0; i < 3; i++) {
        dv[i] = ur[i] - ub[i] * dve;
        dq[i] = h * (y[2 * i + 1] + (R)0.5 * dv[i]);
        y[2 * i + 1] += dv[i];
        y[2 * i] += dq[i];
    }
    R de = h * (ve + (R)0.5 * dve);
    s->key_e = e + de;
    s->key_ve = ve + dve;
    s->X = X;
    s->V = V;
    if (front)
        s->F_front = -(p->key_k * s->key_e + p->key_c * s->key_ve) - s->key_mA;
    s->substeps++;
}

/* One step; the force at the key front (s->F_front) only when `front` (the last step
 * of an update; vc_fw_action_step always). */
static void action_step(vc_fw_action *s, R h, R X, R V, int front)
{
    const vc_fw_action_params *p = &s->p;
    s->t += h;
    if (p->kind == VC_FW_ACTION_PZM) {
        pzm_step(s, h, X, V, front);
        s->X = X;
        s->V = V;
        s->substeps++;
        return;
    }
    forces f;
    R Q[3];
    R *y = s->y;
    /* the forces at the start of the step with the key at its middle (the trapezoidal
     * rule's mean of the key's drive; the implicit = 0 stepper: the key at the end) */
    int imp = p->implicit != 0;
    R Xm = imp ? (R)0.5 * (s->X + X) : X, Vm = imp ? (R)0.5 * (s->V + V) : V;
    eval_forces(s, y, Xm, Vm, 0, &f);
    if (update_modes(s, &f, Xm, h))
        eval_forces(s, y, Xm, Vm, 0, &f);
    torques(s, y, &f, Q);
    /* linearly implicit: the stiff forces at the end of the step linearised about its
     * start, Q1 ~ Q + Jq (theta1 - theta) + Jv (omega1 - omega), the elastic part by the
     * trapezoidal rule and the damping part backward (docs/haptic.md, "Stepper"):
     *   M domega = h (Q + Jq (theta1 - theta) / 2 + Jv domega),
     *   theta1 = theta + h (omega + domega / 2),
     * so (M - h Jv - h^2 Jq / 4) domega = h (Q + h Jq omega / 2): one 2x2 solve (the
     * damper apart). implicit = 0 drops the Jacobian and takes theta1 = theta + h
     * omega1: the semi-implicit Euler of before. */
    R hv = imp ? h : 0, hq = imp ? (R)0.5 * h : 0, hq2 = hq * hq, th = imp ? (R)0.5 : 1;
    R a00 = p->w_I - hv * f.Jv[0][0] - hq2 * f.Jq[0][0];
    R a01 = -hv * f.Jv[0][1] - hq2 * f.Jq[0][1];
    R a10 = -hv * f.Jv[1][0] - hq2 * f.Jq[1][0];
    R a11 = p->h_I - hv * f.Jv[1][1] - hq2 * f.Jq[1][1];
    R r0 = h * (Q[0] + hq * (f.Jq[0][0] * y[1] + f.Jq[0][1] * y[3]));
    R r1 = h * (Q[1] + hq * (f.Jq[1][0] * y[1] + f.Jq[1][1] * y[3]));
    /* one division for both solves: 1/det and 1/a_d from 1/(det a_d) (the 14-cycle
     * vdiv.f32 is a tenth of the step's cycles on the M4F, docs/firmware.md) */
    R det = a00 * a11 - a01 * a10, ad = p->d_m - hv * f.jd_v - hq2 * f.jd_q;
    R inv = 1 / (det * ad), idet = ad * inv;
    R dv[3], dq[3];
    dv[0] = (a11 * r0 - a01 * r1) * idet;
    dv[1] = (a00 * r1 - a10 * r0) * idet;
    dv[2] = h * (Q[2] + hq * f.jd_q * y[5]) * (det * inv);
    for (int i = 0; i < 3; i++) {
        dq[i] = h * (y[2 * i + 1] + th * dv[i]);
        y[2 * i + 1] += dv[i];
        y[2 * i] += dq[i];
    }
    s->X = X;
    s->V = V;
    if (front)
        s->F_front = front_after(s, &f, dq, dv, X - Xm, V - Vm);
    s->substeps++;
}

vc_fw_real vc_fw_action_step(vc_fw_action *s, vc_fw_real h, vc_fw_real X, vc_fw_real V)
{
    action_step(s, h, X, V, 1);
    return s->F_front;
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
    int key = s->p.key_m > 0 && s->p.kind == VC_FW_ACTION_GRAND && s->p.implicit;
    if (key) {
        /* the model key continuous across the new estimate: its deviation from the new
         * quadratic at the state's time */
        R d0 = t0 - t_s;
        s->key_e += s->X - (X + V * d0 + (R)0.5 * A * d0 * d0);
        s->key_ve += s->V - (V + A * d0);
        /* the coupling's static deflection F / key_k taken out by the rendered force
         * low-passed over 1 / key_ff updates (vc_fw.h) */
        s->key_ff += s->p.key_ff * (s->F_front - s->key_ff);
        s->key_mA = s->p.key_m * A - s->key_ff;
    }
    for (int k = 1; k <= n; k++) {
        R dt = t0 + (R)k * h - t_s; /* <= lead_s: from the sample */
        R Xk = X + V * dt + (R)0.5 * A * dt * dt, Vk = V + A * dt;
        if (key)
            key_step(s, h, Xk, Vk, k == n); /* the model key inside the solve (vc_fw.h) */
        else
            action_step(s, h, Xk, Vk, k == n);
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
    if (s->p.kind == VC_FW_ACTION_PZM)
        return s->p.h_blow - s->rc * s->X - s->p.h_Ls * s->y[0];
    return s->p.h_blow - s->p.h_Ls * (s->y[2] - s->th_h0);
}
