/* transient.c - exact RL stepping under the H-bridge and the firmware loop (transient.h). */
#include "transient/transient.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/consts.h"

const char *vc_tran_pwm_str(vc_tran_pwm m)
{
    switch (m) {
    case VC_TRAN_AVERAGED: return "averaged";
    case VC_TRAN_SWITCHED: return "switched";
    }
    return "unknown";
}

void vc_tran_params_default(vc_tran_params *p)
{
    memset(p, 0, sizeof *p);
    p->t_ref_K = 293.15;
    p->alpha_per_K = 0.00393;
    p->g_m_per_s2 = VC_GRAVITY_M_PER_S2;
    p->supply_V = 15;
    p->pwm_frequency_Hz = 20e3;
    p->pwm = VC_TRAN_AVERAGED;
    p->r_th_K_per_W = 15;
    p->c_th_J_per_K = 20;
    p->ambient_K = 293.15;
    p->sample_rate_Hz = 23e3;
    p->range_m = 12e-3;
    p->adc_fullscale_V = 3.3;
    p->adc_bits = 12;
    p->seed = 1;
    p->update_rate_Hz = 1e3;
    p->turns = 1;
    p->bundle_area_m2 = 1;
}

void vc_tran_result_free(vc_tran_result **r)
{
    if (!r || !*r)
        return;
    vc_tran_result *q = *r;
    double *arrays[] = {q->t_s, q->i_A, q->F_mod_N, q->F_target_N, q->F_del_N, q->j_A_per_m2, q->T_K,
                        q->V_V, q->V_R_V, q->V_L_V, q->V_emf_V};
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
        free(arrays[k]);
    free(q->events);
    free(q);
    *r = NULL;
}

/* psi(x) = (1 - (1 + x) e^-x) / x^2 = int_0^1 u e^{-x u} du: so that
 * int_0^h t e^{-t/tau} dt = h^2 psi(h/tau) without cancellation for small x
 * (series sum_k (-x)^k / (k! (k + 2)), 14 terms give 1e-17 for x < 0.1). */
static double psi(double x)
{
    if (x > 0.1)
        return (1.0 - (1.0 + x) * exp(-x)) / (x * x);
    double term = 1.0, sum = 0.5;
    for (int k = 1; k < 14; k++) {
        term *= -x / k;
        sum += term / (k + 2);
    }
    return sum;
}

double vc_tran_rl_step(double i0, double h, double V, double R, double L, double kf, double v0,
                       double s, double ints[3])
{
    double tau = L / R, x = h / tau;
    double alpha = (V - kf * v0) / R, beta = -kf * s / R;
    double p0 = alpha - beta * tau, c = i0 - p0;
    double om = -expm1(-x); /* 1 - e^{-h/tau} */
    double i1 = i0 + beta * h - c * om;
    if (ints) {
        double ps = psi(x), h2 = h * h;
        ints[0] = p0 * h + 0.5 * beta * h2 + c * tau * om;
        ints[1] = p0 * p0 * h + p0 * beta * h2 + beta * beta * h2 * h / 3.0 +
                  2.0 * c * (p0 * tau * om + beta * h2 * ps) - 0.5 * c * c * tau * expm1(-2.0 * x);
        ints[2] = 0.5 * p0 * h2 + beta * h2 * h / 3.0 + c * h2 * ps;
    }
    return i1;
}

/* splitmix64 (Steele, Lea & Flood 2014) and Box-Muller normals. */
typedef struct {
    unsigned long long s;
    double spare;
    int has_spare;
} rng;

static unsigned long long rng_next(rng *r)
{
    unsigned long long z = (r->s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double rng_uniform(rng *r) /* (0, 1) */
{
    return ((double)(rng_next(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static double rng_normal(rng *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    double u1 = rng_uniform(r), u2 = rng_uniform(r);
    double m = sqrt(-2.0 * log(u1));
    r->spare = m * sin(2.0 * VC_PI * u2);
    r->has_spare = 1;
    return m * cos(2.0 * VC_PI * u2);
}

enum { QCAP = 256 };

/* Everything one run carries along. */
typedef struct {
    const vc_tran_params *p;
    const vc_profile *prof;
    vc_tran_result *r;
    /* plant */
    double i, T;
    int k;                   /* knot cursor: t_k <= t < t_k+1 */
    double acc_V, acc_Ri, acc_emf; /* integrals over the current knot interval */
    double acc_per_i;        /* int i dt over the current PWM period */
    double int_i2;           /* int i^2 dt over the run */
    /* queue of commands (apply time, u) */
    double q_t[QCAP], q_u[QCAP];
    int q_head, q_n;
    rng g;
    int adc_max, n_ev_cap;
} sim;

static double prof_t(const vc_profile *pr, int k) { return pr->t_s[0] + k * pr->dt_s; }

/* Cubic Hermite of x with the profile's v as slope, on knot interval k. */
static double prof_x(const vc_profile *pr, double t)
{
    double u = (t - pr->t_s[0]) / pr->dt_s;
    int k = (int)floor(u);
    if (k < 0)
        k = 0;
    if (k > pr->n - 2)
        k = pr->n - 2;
    double s = u - k, h = pr->dt_s;
    double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    return h00 * pr->x_m[k] + h10 * h * pr->v_m_per_s[k] + h01 * pr->x_m[k + 1] +
           h11 * h * pr->v_m_per_s[k + 1];
}

static double prof_lin(const vc_profile *pr, const double *y, double t)
{
    double u = (t - pr->t_s[0]) / pr->dt_s;
    int k = (int)floor(u);
    if (k < 0)
        k = 0;
    if (k > pr->n - 2)
        k = pr->n - 2;
    double s = u - k;
    return y[k] + s * (y[k + 1] - y[k]);
}

static double resistance(const sim *S)
{
    return S->p->r_ref_ohm * (1.0 + S->p->alpha_per_K * (S->T - S->p->t_ref_K));
}

/* The plant's Kf at the profile position x (transient.h: the table is along +y = -x). */
/* The magnets' temperature factor (transient.h): 0 reads 1. */
static double magnet_factor(const vc_tran_params *p)
{
    return p->kf_magnet_factor > 0 ? p->kf_magnet_factor : 1.0;
}

/* Kf(x) of the kfx table, or kf_N_per_A, at the magnets' design temperature. */
static double plant_kf_x(const vc_tran_params *p, double x)
{
    if (p->kfx_n < 2)
        return p->kf_N_per_A;
    double y = -x;
    const double *ys = p->kfx_y_m, *k = p->kfx_N_per_A;
    int n = p->kfx_n;
    if (y <= ys[0])
        return k[0];
    if (y >= ys[n - 1])
        return k[n - 1];
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (ys[mid] <= y)
            lo = mid;
        else
            hi = mid;
    }
    return k[lo] + (k[hi] - k[lo]) * (y - ys[lo]) / (ys[hi] - ys[lo]);
}

double vc_tran_plant_kf(const vc_tran_params *p, double x)
{
    return plant_kf_x(p, x) * magnet_factor(p);
}

/* The interval [*lo, *lo + 1] of the increasing table t (n >= 1) holding v and the
 * weight of its upper end, 0 or 1 beyond the ends (held). */
static double table_bracket(const double *t, int n, double v, int *lo)
{
    *lo = 0;
    if (n < 2 || v <= t[0])
        return 0.0;
    if (v >= t[n - 1]) {
        *lo = n - 2;
        return 1.0;
    }
    int a = 0, b = n - 1;
    while (b - a > 1) {
        int mid = (a + b) / 2;
        if (t[mid] <= v)
            a = mid;
        else
            b = mid;
    }
    *lo = a;
    return (v - t[a]) / (t[a + 1] - t[a]);
}

double vc_tran_plant_l(const vc_tran_params *p, double x, double i)
{
    const vc_tran_lxi *t = &p->lxi;
    if (t->nx < 1 || t->ni < 1 || !t->L_H)
        return p->l_H;
    int jx, mi, ni = t->ni;
    double wx = table_bracket(t->y_m, t->nx, -x, &jx);
    double wi = table_bracket(t->i_A, ni, i, &mi);
    int jx1 = t->nx > 1 ? jx + 1 : jx, mi1 = ni > 1 ? mi + 1 : mi;
    const double *L = t->L_H;
    double a = L[jx * ni + mi] + wi * (L[jx * ni + mi1] - L[jx * ni + mi]);
    double b = L[jx1 * ni + mi] + wi * (L[jx1 * ni + mi1] - L[jx1 * ni + mi]);
    return a + wx * (b - a);
}

/* Row j of the Kf(x, i) table at current i (linear, held beyond the ends): a row whose
 * entries are equal gives that entry exactly (K + w 0). */
static double kf_row(const vc_tran_lxi *t, int j, double i)
{
    int m;
    double w = table_bracket(t->i_A, t->ni, i, &m);
    const double *K = t->kf_N_per_A + j * t->ni;
    return t->ni > 1 ? K[m] + w * (K[m + 1] - K[m]) : K[0];
}

double vc_tran_plant_kf_i(const vc_tran_params *p, double x, double i)
{
    const vc_tran_lxi *t = &p->lxi;
    if (t->nx < 1 || t->ni < 1 || !t->kf_N_per_A)
        return vc_tran_plant_kf(p, x);
    /* along y as vc_tran_plant_kf, the same expression: a table whose rows do not depend
     * on i gives the kfx table's Kf(x) bit for bit */
    double y = -x;
    int n = t->nx;
    if (y <= t->y_m[0])
        return kf_row(t, 0, i) * magnet_factor(p);
    if (y >= t->y_m[n - 1])
        return kf_row(t, n - 1, i) * magnet_factor(p);
    int lo;
    (void)table_bracket(t->y_m, n, y, &lo);
    double ka = kf_row(t, lo, i), kb = kf_row(t, lo + 1, i);
    return (ka + (kb - ka) * (y - t->y_m[lo]) / (t->y_m[lo + 1] - t->y_m[lo])) * magnet_factor(p);
}

static void record_knot(sim *S, int k)
{
    const vc_tran_params *p = S->p;
    const vc_profile *pr = S->prof;
    vc_tran_result *r = S->r;
    r->i_A[k] = S->i;
    r->F_del_N[k] = vc_tran_plant_kf_i(p, pr->x_m[k], S->i) * S->i;
    r->F_mod_N[k] = pr->F_N[k];
    r->F_target_N[k] = pr->F_N[k] - p->mass_kg * (pr->a_m_per_s2[k] + p->g_m_per_s2); /* eq. 8 */
    r->j_A_per_m2[k] = p->turns * S->i / p->bundle_area_m2;
    r->T_K[k] = S->T;
}

/* Advance the plant from t_a to t_b under constant V, splitting at profile knots. */
static void advance(sim *S, double t_a, double t_b, double V)
{
    const vc_tran_params *p = S->p;
    const vc_profile *pr = S->prof;
    vc_tran_result *r = S->r;
    double t = t_a;
    for (int guard = 0; t < t_b && guard < pr->n + 2; guard++) {
        double tk1 = prof_t(pr, S->k + 1);
        double te = t_b < tk1 ? t_b : tk1;
        double h = te - t;
        if (h > 0) {
            /* the coil's velocity along its force: -v (transient.h) */
            double s = -(pr->v_m_per_s[S->k + 1] - pr->v_m_per_s[S->k]) / pr->dt_s;
            double v0 = -pr->v_m_per_s[S->k] + s * (t - prof_t(pr, S->k));
            double R = resistance(S), ints[3];
            double i0 = S->i;
            /* Kf held at the step's mid position (and start current, as L): the steps are
             * at most one profile sample, over which Kf(x, i) hardly changes; the balance
             * below stays exact */
            double xm = prof_x(pr, t + 0.5 * h);
            double kf = vc_tran_plant_kf_i(p, xm, i0);
            /* L_inc(x, i) at the step's start current (transient.h) */
            double L = vc_tran_plant_l(p, xm, i0);
            double i1 = vc_tran_rl_step(i0, h, V, R, L, kf, v0, s, ints);
            double ej = R * ints[1];
            r->E_in_J += V * ints[0];
            r->E_joule_J += ej;
            S->int_i2 += ints[1];
            r->E_mech_J += kf * (v0 * ints[0] + s * ints[2]);
            r->dE_mag_J += 0.5 * L * (i1 * i1 - i0 * i0);
            S->acc_V += V * h;
            S->acc_per_i += ints[0];
            S->acc_Ri += R * ints[0];
            S->acc_emf += kf * (v0 + 0.5 * s * h) * h;
            /* thermal lump, exact for the step's mean power */
            double tau_th = p->r_th_K_per_W * p->c_th_J_per_K;
            double T_inf = p->ambient_K + p->r_th_K_per_W * ej / h;
            S->T = T_inf + (S->T - T_inf) * exp(-h / tau_th);
            S->i = i1;
            if (fabs(i1) > r->i_peak_A)
                r->i_peak_A = fabs(i1);
            if (S->T - p->ambient_K > r->T_rise_K)
                r->T_rise_K = S->T - p->ambient_K;
        }
        t = te;
        if (te >= tk1) { /* reached knot k + 1 */
            int k = S->k;
            double dt = pr->dt_s;
            r->V_V[k] = S->acc_V / dt;
            r->V_R_V[k] = S->acc_Ri / dt;
            r->V_emf_V[k] = S->acc_emf / dt;
            r->V_L_V[k] = r->V_V[k] - r->V_R_V[k] - r->V_emf_V[k];
            S->acc_V = S->acc_Ri = S->acc_emf = 0;
            record_knot(S, k + 1);
            if (S->k < pr->n - 2)
                S->k++;
            else
                break;
        }
    }
}

static int sgn(double x) { return (x > 0) - (x < 0); }

/* The positive pulse [on, off) of a period under command u (times from its start),
 * with the dead time placed by the current's sign (transient.h). */
static void pwm_pulse(const sim *S, double u, double *on, double *off)
{
    const vc_tran_params *p = S->p;
    double T = 1.0 / p->pwm_frequency_Hz, td = p->dead_time_s;
    double D = 0.5 * (1.0 + u);
    int si = sgn(S->i);
    *on = 0;
    *off = D * T;
    if (D > 0 && D < 1 && td > 0) {
        if (si > 0)
            *on = td < *off ? td : *off;
        else if (si < 0)
            *off = *off + td < T ? *off + td : T;
    }
}

static double pwm_mean(const sim *S, double u)
{
    double on, off, T = 1.0 / S->p->pwm_frequency_Hz;
    pwm_pulse(S, u, &on, &off);
    return S->p->supply_V * (2.0 * (off - on) / T - 1.0);
}

/* One PWM period [t_a, t_b] under command u (t_b - t_a may be shorter at the end). */
static double pwm_period(sim *S, double t_a, double t_b, double u)
{
    const vc_tran_params *p = S->p;
    double Vs = p->supply_V, on, off;
    double V_mean = pwm_mean(S, u);
    if (p->pwm == VC_TRAN_AVERAGED) {
        advance(S, t_a, t_b, V_mean);
        return V_mean;
    }
    pwm_pulse(S, u, &on, &off);
    double e1 = t_a + on, e2 = t_a + off;
    if (e1 > t_a)
        advance(S, t_a, e1 < t_b ? e1 : t_b, -Vs);
    if (e2 > e1 && e1 < t_b)
        advance(S, e1, e2 < t_b ? e2 : t_b, Vs);
    if (e2 < t_b)
        advance(S, e2, t_b, -Vs);
    return V_mean;
}

/* The sensor chain for one sample at t: Hall pair, noise, ADC; into the loop. */
static void do_sample(sim *S, vc_fw *fw, double t)
{
    const vc_tran_params *p = S->p;
    vc_tran_result *r = S->r;
    double x = prof_x(S->prof, t);
    double sd = sqrt(2.0) * p->noise_m;
    double nf = sd > 0 ? sd * rng_normal(&S->g) : 0, nr = sd > 0 ? sd * rng_normal(&S->g) : 0;
    vc_tran_event ev = {0, 0, 0, 0, 0, 0, 0};
    if (p->adc_bits > 0) {
        double vfs = p->adc_fullscale_V, lsb = vfs / (double)(S->adc_max + 1);
        double uf = vfs * (0.5 + (x + nf - p->hall_center_m) / p->range_m);
        double ur = vfs * (0.5 - (x + nr - p->hall_center_m) / p->range_m);
        double cf = floor(uf / lsb), cr = floor(ur / lsb);
        if (cf < 0 || cf > S->adc_max || cr < 0 || cr > S->adc_max)
            r->n_adc_clipped++;
        cf = cf < 0 ? 0 : (cf > S->adc_max ? S->adc_max : cf);
        cr = cr < 0 ? 0 : (cr > S->adc_max ? S->adc_max : cr);
        ev.kind = 0;
        ev.a = (int)cf;
        ev.b = (int)cr;
        vc_fw_sample(fw, ev.a, ev.b);
    } else {
        ev.kind = 1;
        ev.x = x + 0.5 * (nf + nr);
        vc_fw_sample_position(fw, ev.x);
    }
    if (r->events && r->n_events < S->n_ev_cap)
        r->events[r->n_events++] = ev;
    r->n_samples++;
}

static double fmod_profile(double t, double x, double v, double a, void *user)
{
    (void)x;
    (void)v;
    (void)a;
    const sim *S = user;
    return prof_lin(S->prof, S->prof->F_N, t);
}

static vc_status do_update(sim *S, vc_fw *fw, double t, double *u_out, vc_error *err)
{
    vc_tran_result *r = S->r;
    vc_fw_out o;
    double u = vc_fw_update(fw, t, fmod_profile, S, &o);
    r->n_updates++;
    if (o.saturated)
        r->n_saturated++;
    if (fabs(o.V_ref_V) > r->V_peak_V)
        r->V_peak_V = fabs(o.V_ref_V);
    if (r->events && r->n_events < S->n_ev_cap) {
        vc_tran_event ev = {2, 0, 0, 0, t, o.F_mod_N, u};
        r->events[r->n_events++] = ev;
    }
    if (u_out) {
        *u_out = u;
        return VC_OK;
    }
    if (S->q_n == QCAP)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "control delay %g s spans more than %d update periods",
                            S->p->delay_s, QCAP);
    int slot = (S->q_head + S->q_n) % QCAP;
    S->q_t[slot] = t + S->p->delay_s;
    S->q_u[slot] = u;
    S->q_n++;
    return VC_OK;
}

/* The L(x, i) and Kf(x, i) tables (transient.h): positions and currents increasing, L and
 * Kf > 0. */
static vc_status check_lxi(const vc_tran_params *p, vc_error *err)
{
    const vc_tran_lxi *t = &p->lxi;
    if (t->nx < 0 || t->ni < 0 || (t->nx > 0 && t->ni < 1))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "plant L(x, i) table of %d positions and %d currents", t->nx, t->ni);
    for (int j = 0; j < t->nx; j++)
        if (!isfinite(t->y_m[j]) || (j > 0 && !(t->y_m[j] > t->y_m[j - 1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "plant L(x, i) table position %d: y %g m (positions must increase)",
                                j + 1, t->y_m[j]);
    for (int m = 0; m < (t->nx > 0 ? t->ni : 0); m++)
        if (!isfinite(t->i_A[m]) || (m > 0 && !(t->i_A[m] > t->i_A[m - 1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "plant L(x, i) table current %d: %g A (currents must increase)",
                                m + 1, t->i_A[m]);
    for (int k = 0; t->L_H && k < t->nx * t->ni; k++)
        if (!(t->L_H[k] > 0) || !isfinite(t->L_H[k]))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "plant L(x, i) table entry %d: %g H (expected > 0)", k + 1,
                                t->L_H[k]);
    for (int k = 0; t->kf_N_per_A && k < t->nx * t->ni; k++)
        if (!(t->kf_N_per_A[k] > 0) || !isfinite(t->kf_N_per_A[k]))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "plant Kf(x, i) table entry %d: %g N/A (expected > 0)", k + 1,
                                t->kf_N_per_A[k]);
    return VC_OK;
}

static vc_status check_params(const vc_tran_params *p, const vc_fw_params *fw,
                              const vc_profile *prof, vc_error *err)
{
    if (!(p->l_H > 0) || !(p->r_ref_ohm > 0) || !(p->kf_N_per_A > 0) || !(p->mass_kg >= 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "plant R %g ohm, L %g H, Kf %g N/A, mass %g kg (expected > 0)",
                            p->r_ref_ohm, p->l_H, p->kf_N_per_A, p->mass_kg);
    for (int j = 0; j < p->kfx_n; j++)
        if (!(p->kfx_N_per_A[j] > 0) || !isfinite(p->kfx_y_m[j]) ||
            (j > 0 && !(p->kfx_y_m[j] > p->kfx_y_m[j - 1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "plant Kf(x) table point %d: y %g m, Kf %g N/A (positions must "
                                "increase, Kf be > 0)",
                                j + 1, p->kfx_y_m[j], p->kfx_N_per_A[j]);
    if (!(p->kf_magnet_factor >= 0) || !isfinite(p->kf_magnet_factor))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "plant Kf magnet temperature factor %g (expected > 0, or 0: none)",
                            p->kf_magnet_factor);
    vc_status st = check_lxi(p, err);
    if (st != VC_OK)
        return st;
    if (!(p->pwm_frequency_Hz > 0) || !(p->sample_rate_Hz > 0) || !(p->update_rate_Hz > 0) ||
        !(p->supply_V > 0) || !(p->delay_s >= 0) || !(p->dead_time_s >= 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "PWM %g Hz, sampling %g Hz, update %g Hz, supply %g V, delay %g s, "
                            "dead time %g s (rates and supply expected > 0)",
                            p->pwm_frequency_Hz, p->sample_rate_Hz, p->update_rate_Hz,
                            p->supply_V, p->delay_s, p->dead_time_s);
    if (p->delay_s * p->update_rate_Hz > QCAP - 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "control delay %g s spans more than %d update periods", p->delay_s,
                            QCAP - 2);
    if (p->dead_time_s * p->pwm_frequency_Hz >= 0.5)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "dead time %g s is half the PWM period or more", p->dead_time_s);
    if (!(p->r_th_K_per_W > 0) || !(p->c_th_J_per_K > 0) || !(p->turns > 0) ||
        !(p->bundle_area_m2 > 0) || !(p->range_m > 0) || !(p->adc_fullscale_V > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "thermal R %g K/W, C %g J/K, turns %g, bundle %g m2, sensor range "
                            "%g m, ADC %g V (expected > 0)",
                            p->r_th_K_per_W, p->c_th_J_per_K, p->turns, p->bundle_area_m2,
                            p->range_m, p->adc_fullscale_V);
    if (p->adc_bits < 0 || p->adc_bits > 30)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "ADC of %d bits (0..30)", p->adc_bits);
    if (!(fw->kf_N_per_A > 0) || !(fw->r_ohm > 0) || !(fw->l_H > 0) || !(fw->supply_V > 0) ||
        fw->window < 3 || fw->window > VC_FW_MAX_WINDOW)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "controller Kf %g, R %g, L %g, supply %g, window %d (expected > 0, "
                            "window 3..%d)",
                            fw->kf_N_per_A, fw->r_ohm, fw->l_H, fw->supply_V, fw->window,
                            VC_FW_MAX_WINDOW);
    if (!prof || prof->n < 2 || !(prof->dt_s > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "profile with fewer than 2 samples");
    return VC_OK;
}

/* The run's clock: profile span, PWM/sample/update periods and the event cursors. */
typedef struct {
    double t0, t_end, dur, Tp, Ts, Tu;
    long ks, ku; /* next sample and update index */
    double u_act; /* command applied in the current PWM period */
} tran_clock;

/* Events (samples and updates) allowed between two PWM period starts. */
enum { TRAN_EVENTS_PER_PERIOD = 1000000 };

/* Result arrays, the simulation state and the firmware; VC_ERR_NOMEM when any fails
 * (what was allocated stays on *rp, *Sp, *fwp for the caller to free). */
static vc_status tran_alloc(const vc_tran_params *p, const vc_profile *prof, const tran_clock *c,
                            vc_tran_result **rp, sim **Sp, vc_fw **fwp, vc_error *err)
{
    vc_tran_result *r = *rp = calloc(1, sizeof *r);
    sim *S = *Sp = calloc(1, sizeof *S);
    *fwp = malloc(sizeof **fwp);
    if (!r || !S || !*fwp)
        goto nomem;
    int n = prof->n;
    r->n = n;
    double **arrays[] = {&r->t_s, &r->i_A, &r->F_mod_N, &r->F_target_N, &r->F_del_N, &r->j_A_per_m2,
                         &r->T_K, &r->V_V, &r->V_R_V, &r->V_L_V, &r->V_emf_V};
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++)
        if (!(*arrays[a] = calloc((size_t)n, sizeof(double))))
            goto nomem;
    S->n_ev_cap = 0;
    if (p->record_trace) {
        double ne = c->dur / c->Ts + c->dur / c->Tu + 8;
        S->n_ev_cap = (int)ne;
        if (!(r->events = malloc((size_t)S->n_ev_cap * sizeof *r->events)))
            goto nomem;
    }
    return VC_OK;
nomem:
    return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for a %d-sample transient",
                        prof->n);
}

/* t0: one sample, the first update, its command held from the start with the current
 * at its steady state (the loop was running with the key at rest). */
static vc_status tran_start(sim *S, vc_fw *fw, tran_clock *c, vc_error *err)
{
    const vc_tran_params *p = S->p;
    const vc_profile *prof = S->prof;
    do_sample(S, fw, c->t0);
    c->ks = 1;
    vc_status st = do_update(S, fw, c->t0, &c->u_act, err);
    if (st != VC_OK)
        return st;
    c->ku = 1;
    /* steady state under the first command's mean voltage; the dead time's side
     * depends on the current's sign, so settle the sign with a second pass */
    double v0 = -prof->v_m_per_s[0]; /* along the force */
    double kf = vc_tran_plant_kf_i(p, prof->x_m[0], 0.0);
    S->i = (pwm_mean(S, c->u_act) - kf * v0) / resistance(S);
    kf = vc_tran_plant_kf_i(p, prof->x_m[0], S->i); /* Kf(x, i) at that current */
    S->i = (pwm_mean(S, c->u_act) - kf * v0) / resistance(S);
    if (p->pwm == VC_TRAN_SWITCHED) {
        /* the periodic steady state's value at the period start (the ripple's
         * trough): one period maps i to E i + b, so i* = b / (1 - E) */
        double on, off, R = resistance(S), L = vc_tran_plant_l(p, prof->x_m[0], S->i);
        pwm_pulse(S, c->u_act, &on, &off);
        double b = vc_tran_rl_step(0.0, on, -p->supply_V, R, L, kf, v0, 0, NULL);
        b = vc_tran_rl_step(b, off - on, p->supply_V, R, L, kf, v0, 0, NULL);
        b = vc_tran_rl_step(b, c->Tp - off, -p->supply_V, R, L, kf, v0, 0, NULL);
        S->i = b / -expm1(-c->Tp * R / L);
    }
    record_knot(S, 0);
    S->r->i_peak_A = fabs(S->i);
    return VC_OK;
}

/* The loop's events up to the period start t_a, in time order (samples first), then
 * the delayed commands due by then. */
static vc_status tran_catch_up(sim *S, vc_fw *fw, tran_clock *c, double t_a, vc_error *err)
{
    int guard = 0;
    for (; guard < TRAN_EVENTS_PER_PERIOD; guard++) {
        double ts = c->t0 + c->ks * c->Ts, tu = c->t0 + c->ku * c->Tu;
        double tn = ts <= tu ? ts : tu;
        if (tn > t_a + 1e-9 * c->Tp || tn > c->t_end)
            break;
        if (ts <= tu) {
            do_sample(S, fw, ts);
            c->ks++;
        } else {
            vc_status st = do_update(S, fw, tu, NULL, err);
            if (st != VC_OK)
                return st;
            c->ku++;
        }
    }
    if (guard == TRAN_EVENTS_PER_PERIOD)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "more than %d samples and updates in one PWM period (sampling %g "
                            "Hz, update %g Hz, PWM %g Hz): the event loop was capped",
                            TRAN_EVENTS_PER_PERIOD, 1.0 / c->Ts, 1.0 / c->Tu, 1.0 / c->Tp);
    while (S->q_n > 0 && S->q_t[S->q_head] <= t_a + 1e-9 * c->Tp) {
        c->u_act = S->q_u[S->q_head];
        S->q_head = (S->q_head + 1) % QCAP;
        S->q_n--;
    }
    return VC_OK;
}

/* One PWM period [t_a, t_b): the plant under the period's command. */
static void tran_period(sim *S, const tran_clock *c, double t_a, double t_b)
{
    const vc_tran_params *p = S->p;
    const vc_profile *prof = S->prof;
    vc_tran_result *r = S->r;
    int n = prof->n;
    S->acc_per_i = 0;
    double Vm = pwm_period(S, t_a, t_b, c->u_act);
    if (p->pwm == VC_TRAN_SWITCHED && t_b > t_a) {
        /* the delivered force at the samples in [t_a, t_b) (and at t_end in the
         * last period) is the period's mean: the knots fall on the ripple's
         * trough, and the key's mass does not feel the PWM ripple */
        double eps = 1e-9 * prof->dt_s;
        int k_lo = (int)ceil((t_a - c->t0 - eps) / prof->dt_s);
        int k_hi = t_b >= c->t_end ? n - 1 : (int)ceil((t_b - c->t0 - eps) / prof->dt_s) - 1;
        double i_mean = S->acc_per_i / (t_b - t_a);
        double F = vc_tran_plant_kf_i(p, prof_x(prof, 0.5 * (t_a + t_b)), i_mean) * S->acc_per_i /
                   (t_b - t_a);
        for (int k = k_lo < 0 ? 0 : k_lo; k <= k_hi && k < n; k++)
            r->F_del_N[k] = F;
    }
    if (fabs(Vm) > r->V_applied_peak_V)
        r->V_applied_peak_V = fabs(Vm);
}

/* Summary figures: force errors, current densities, energy, heating, latency. */
static void tran_figures(const sim *S, const tran_clock *c)
{
    const vc_tran_params *p = S->p;
    vc_tran_result *r = S->r;
    int n = r->n;
    /* the last knot's voltage terms repeat the interval before it */
    if (n >= 2) {
        r->V_V[n - 1] = r->V_V[n - 2];
        r->V_R_V[n - 1] = r->V_R_V[n - 2];
        r->V_L_V[n - 1] = r->V_L_V[n - 2];
        r->V_emf_V[n - 1] = r->V_emf_V[n - 2];
    }
    double se = 0, pe = 0;
    int kpe = 0;
    for (int k = 0; k < n; k++) {
        double e = r->F_del_N[k] - r->F_target_N[k];
        se += e * e;
        if (fabs(e) > pe) {
            pe = fabs(e);
            kpe = k;
        }
        double j = fabs(r->j_A_per_m2[k]);
        if (j > r->j_peak_A_per_m2)
            r->j_peak_A_per_m2 = j;
    }
    double jp = p->turns * r->i_peak_A / p->bundle_area_m2;
    if (jp > r->j_peak_A_per_m2)
        r->j_peak_A_per_m2 = jp;
    double dur = c->dur;
    r->force_rms_error_N = sqrt(se / n);
    r->force_peak_error_N = pe;
    r->t_force_peak_error_s = r->t_s[kpe];
    r->E_j_J = r->E_joule_J;
    r->P_j_mean_W = dur > 0 ? r->E_joule_J / dur : 0;
    r->j_rms_A_per_m2 = dur > 0 ? p->turns * sqrt(S->int_i2 / dur) / p->bundle_area_m2 : 0;
    r->T_rise_steady_K = r->P_j_mean_W * p->r_th_K_per_W;
    r->latency_s = p->delay_s + c->Tp;
}

vc_status vc_tran_run(const vc_tran_params *p, const vc_fw_params *fwp, const vc_profile *prof,
                      vc_tran_result **out, vc_error *err)
{
    *out = NULL;
    vc_status st = check_params(p, fwp, prof, err);
    if (st != VC_OK)
        return st;
    tran_clock c = {0};
    c.t0 = prof->t_s[0];
    c.t_end = prof_t(prof, prof->n - 1);
    c.dur = c.t_end - c.t0;
    c.Tp = 1.0 / p->pwm_frequency_Hz;
    c.Ts = 1.0 / p->sample_rate_Hz;
    c.Tu = 1.0 / p->update_rate_Hz;
    double n_per = ceil(c.dur / c.Tp - 1e-9);
    if (n_per > 2e8 || c.dur / c.Ts > 2e8)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "%.3g PWM periods or samples: profile too long for these rates",
                            n_per);
    vc_tran_result *r = NULL;
    sim *S = NULL;
    vc_fw *fw = NULL;
    if ((st = tran_alloc(p, prof, &c, &r, &S, &fw, err)) != VC_OK)
        goto fail;
    for (int k = 0; k < prof->n; k++)
        r->t_s[k] = prof_t(prof, k);
    S->p = p;
    S->prof = prof;
    S->r = r;
    S->T = p->ambient_K;
    S->g.s = p->seed;
    S->adc_max = p->adc_bits > 0 ? (int)((1L << p->adc_bits) - 1) : 0;
    r->duration_s = c.dur;
    vc_fw_init(fw, fwp);
    if ((st = tran_start(S, fw, &c, err)) != VC_OK)
        goto fail;
    for (long per = 0; per < (long)n_per; per++) {
        double t_a = c.t0 + per * c.Tp, t_b = c.t0 + (per + 1) * c.Tp;
        if (t_b > c.t_end)
            t_b = c.t_end;
        if ((st = tran_catch_up(S, fw, &c, t_a, err)) != VC_OK)
            goto fail;
        tran_period(S, &c, t_a, t_b);
    }
    tran_figures(S, &c);
    free(fw);
    free(S);
    *out = r;
    return VC_OK;
fail:
    free(fw);
    free(S);
    vc_tran_result_free(&r);
    return st;
}

void vc_tran_check(vc_tran_result *r, const vc_tran_limits *lim)
{
    struct {
        const char *name;
        double value, limit;
    } c[VC_TRAN_MAX_CHECKS] = {
        {"voltage_peak", r->V_peak_V, lim->voltage_peak_V},
        {"current_peak", r->i_peak_A, lim->current_peak_A},
        {"j_peak", r->j_peak_A_per_m2, lim->j_peak_A_per_m2},
        {"j_rms", r->j_rms_A_per_m2, lim->j_rms_A_per_m2},
        {"temperature_rise", r->T_rise_K, lim->temperature_rise_K},
        {"force_rms_error", r->force_rms_error_N, lim->force_rms_error_N},
        {"force_peak_error", r->force_peak_error_N, lim->force_peak_error_N},
        {"latency", r->latency_s, lim->latency_s},
    };
    r->n_failed = 0;
    for (int k = 0; k < VC_TRAN_MAX_CHECKS; k++)
        if (c[k].limit > 0 && !(c[k].value <= c[k].limit))
            r->failed[r->n_failed++] = c[k].name;
    r->pass = r->n_failed == 0;
}

vc_status vc_tran_trace_write(FILE *fp, const vc_tran_result *r)
{
    fprintf(fp, "# vcoil transient trace: S front rear (ADC counts) | P x (m) | U t F_mod u\n");
    for (int e = 0; e < r->n_events; e++) {
        const vc_tran_event *ev = &r->events[e];
        if (ev->kind == 0)
            fprintf(fp, "S %d %d\n", ev->a, ev->b);
        else if (ev->kind == 1)
            fprintf(fp, "P %a\n", ev->x);
        else
            fprintf(fp, "U %a %a %a\n", ev->t, ev->F_mod, ev->u);
    }
    return ferror(fp) ? VC_ERR_IO : VC_OK;
}
