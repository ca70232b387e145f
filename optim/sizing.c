/* sizing.c - the presizing problem (paper 2.5.1): profile reduction, scaled
 * objective and constraints with exact gradients, physical figures, KKT check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_multifit.h>

#include "core/consts.h"
#include "core/dual.h"
#include "optim/optim_int.h"

const char *vc_objective_kind_str(vc_objective_kind k)
{
    switch (k) {
    case VC_OBJ_SUM: return "sum";
    case VC_OBJ_MAX: return "max";
    case VC_OBJ_WEIGHTED: return "weighted";
    }
    return "?";
}

void vc_sizing_limits_from_design(const vc_design *d, vc_sizing_limits *lim)
{
    memset(lim, 0, sizeof *lim);
    lim->h_b_lo = d->optim.h_b_min_m;
    lim->h_b_hi = d->optim.h_b_max_m;
    lim->l_b_lo = d->optim.l_b_min_m;
    lim->l_b_hi = d->optim.l_b_max_m;
    lim->mass_max_kg = d->limits.mass_max_kg;
    lim->magnet_min_m = d->limits.magnet_min_thickness_m;
    lim->h_b_max_m = d->limits.coil_height_max_m;
    lim->j_peak_max_A_per_m2 = d->limits.j_peak_max_A_per_m2;
    lim->j_rms_max_A_per_m2 = d->limits.j_rms_max_A_per_m2;
    lim->V_peak_max_V = d->limits.voltage_peak_max_V;
    lim->I_peak_max_A = d->limits.current_peak_max_A;
    lim->g_m_per_s2 = VC_G0;
    lim->objective = (vc_objective_kind)d->optim.objective;
    lim->rate_window_s = 1.0 / d->control.update_rate_Hz;
    lim->underhung = d->magnet.overhang_m > 0 || d->magnet.height_m == 0;
    lim->overhang_m = d->magnet.overhang_m;
    lim->magnet_mass_max_kg = d->limits.magnet_mass_max_kg;
    lim->kf_stroke_min = d->limits.kf_stroke_min;
}

void vc_sizing_free(vc_sizing **s)
{
    if (!s || !*s)
        return;
    for (int k = 0; k < (*s)->np; k++)
        free((*s)->prof[k].buf);
    free(*s);
    *s = NULL;
}

/* d/dt as the secant over a window of `window_s` centred on each sample (clipped
 * at the ends; at least the neighbouring samples). The drive's L di/dt term is
 * taken over one control period: the firmware updates its reference at that rate
 * (paper 2.1.1, eq. 9), so a force step faster than the period is not a voltage
 * the drive is asked for, and the sampled profile's sub-period spikes (felt
 * contacts) would otherwise dominate the peak voltage. */
static void derivative(const double *t, const double *y, int n, double window_s, double *dy)
{
    int a = 0, b = 0;
    for (int i = 0; i < n; i++) {
        while (a < i && t[i] - t[a + 1] >= 0.5 * window_s)
            a++;
        if (a > i)
            a = i;
        if (b < i)
            b = i;
        while (b < n - 1 && t[b] - t[i] < 0.5 * window_s)
            b++;
        int lo = a < i ? a : (i > 0 ? i - 1 : 0), hi = b > i ? b : (i < n - 1 ? i + 1 : n - 1);
        dy[i] = (y[hi] - y[lo]) / (t[hi] - t[lo]);
    }
}

static void add_con(vc_sizing *s, int kind, int prof, const char *name)
{
    s->con_kind[s->nc] = kind;
    s->con_prof[s->nc] = prof;
    snprintf(s->con_name[s->nc], sizeof s->con_name[0], "%s", name);
    s->nc++;
}

/* The three integrals of E_j with Kf along the samples (trapezoidal rule). */
static void integrals(sz_profile *q)
{
    q->IFF = q->IFG = q->IGG = 0;
    for (int i = 0; i + 1 < q->n; i++) {
        double h = q->t[i + 1] - q->t[i], a = q->sw[i] * q->sw[i], b = q->sw[i + 1] * q->sw[i + 1];
        q->IFF += 0.5 * h * (a * q->F[i] * q->F[i] + b * q->F[i + 1] * q->F[i + 1]);
        q->IFG += 0.5 * h * (a * q->F[i] * q->G[i] + b * q->F[i + 1] * q->G[i + 1]);
        q->IGG += 0.5 * h * (a * q->G[i] * q->G[i] + b * q->G[i + 1] * q->G[i + 1]);
    }
    q->T = q->t[q->n - 1] - q->t[0];
}

/* Copy profile k, derive F and G = a + g rates over the control window, and
 * reduce it to the three integrals of E_j (trapezoidal rule). */
static vc_status load_profile(vc_sizing *s, const vc_sizing_profile *sp, int k, vc_error *err)
{
    sz_profile *q = &s->prof[k];
    const vc_sizing_limits *lim = &s->lim;
    int n = sp->n;
    if (n < 2)
        return vc_error_set(err, VC_ERR_INPUT, sp->name, 0, "a profile needs at least 2 samples");
    snprintf(q->name, sizeof q->name, "%s", sp->name ? sp->name : "profile");
    q->weight = sp->weight;
    q->n = n;
    q->buf = malloc((size_t)n * 7 * sizeof(double));
    if (!q->buf)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    q->t = q->buf;
    q->F = q->buf + n;
    q->G = q->buf + 2 * n;
    q->v = q->buf + 3 * n;
    q->dF = q->buf + 4 * n;
    q->dG = q->buf + 5 * n;
    q->sw = q->buf + 6 * n;
    for (int i = 0; i < n; i++) {
        q->sw[i] = 1;
        q->t[i] = sp->t_s[i];
        q->F[i] = sp->F_N[i];
        q->G[i] = (sp->a_m_per_s2 ? sp->a_m_per_s2[i] : 0) + lim->g_m_per_s2;
        q->v[i] = sp->v_m_per_s ? sp->v_m_per_s[i] : 0;
    }
    /* without a stroke from the caller: the displacement from the first sample,
     * x(t) - x(0) = int v dt (trapezoidal; profiles start at rest, x(0) = 0) */
    double x = 0;
    for (int i = 0; lim->stroke_m <= 0 && i + 1 < n; i++) {
        x += 0.5 * (q->t[i + 1] - q->t[i]) * (q->v[i] + q->v[i + 1]);
        s->stroke_v_m = fmax(s->stroke_v_m, fabs(x));
    }
    derivative(q->t, q->F, n, lim->rate_window_s, q->dF);
    derivative(q->t, q->G, n, lim->rate_window_s, q->dG);
    integrals(q);
    return VC_OK;
}

vc_status vc_sizing_set_kf_along(vc_sizing *s, int k, const double *sw, vc_error *err)
{
    if (k < 0 || k >= s->np)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "no profile %d in the sizing", k);
    sz_profile *q = &s->prof[k];
    for (int i = 0; i < q->n; i++) {
        if (sw && !(sw[i] > 0))
            return vc_error_set(err, VC_ERR_NUMERIC, q->name, 0,
                                "Kf along the travel is not positive at sample %d", i);
        q->sw[i] = sw ? sw[i] : 1;
    }
    integrals(q);
    return VC_OK;
}

/* Effective upper bounds. The magnets must keep a positive thickness wherever
 * the model is evaluated: the domain of l_b stops just short of D = 0, the width
 * constraint then enforces D >= the minimum magnet thickness. */
static vc_status set_bounds(vc_sizing *s, vc_error *err)
{
    const vc_sizing_limits *lim = &s->lim;
    const vc_actuator_params *p = &s->p;
    double l_dom = p->magnet_thickness_m > 0 ? p->width_m - 2 * p->clearance_m - 1e-9
                                             : p->width_m - 2 * p->clearance_m - 2e-6;
    s->l_hi_eff = fmin(lim->l_b_hi, l_dom);
    s->h_hi_eff = lim->h_b_max_m > 0 ? fmin(lim->h_b_hi, lim->h_b_max_m) : lim->h_b_hi;
    /* a coil centred on fixed magnets needs a window >= 0: h_b <= gap + h_m (the
     * model's domain; the underhang row then keeps it inside the magnets) */
    if (p->centred && p->magnet_height_m > 0)
        s->h_hi_eff = fmin(s->h_hi_eff, p->magnet_gap_m + p->magnet_height_m - 1e-9);
    if (!(s->l_hi_eff > lim->l_b_lo) || !(s->h_hi_eff > lim->h_b_lo))
        return vc_error_set(err, VC_ERR_CHECK, NULL, 0,
                            "no room: l_b must stay below %.4g mm (key width) and h_b below %.4g mm, "
                            "under the lower bounds %.4g mm / %.4g mm",
                            l_dom * 1e3, (lim->h_b_max_m > 0 ? lim->h_b_max_m : lim->h_b_hi) * 1e3,
                            lim->l_b_lo * 1e3, lim->h_b_lo * 1e3);
    return VC_OK;
}

/* The per-profile rows: j peak and RMS, V and I peak where the limits ask, and the
 * epigraph row of the all-profiles problem (shared by the flat and round sizings). */
static void add_profile_cons(vc_sizing *s, const vc_sizing_limits *lim)
{
    char nm[96];
    for (int k = 0; k < s->np; k++) {
        if (lim->j_peak_max_A_per_m2 > 0) {
            snprintf(nm, sizeof nm, "j_peak[%s]", s->prof[k].name);
            add_con(s, SZ_JPEAK, k, nm);
        }
        if (lim->j_rms_max_A_per_m2 > 0) {
            snprintf(nm, sizeof nm, "j_rms[%s]", s->prof[k].name);
            add_con(s, SZ_JRMS, k, nm);
        }
        if (lim->V_peak_max_V > 0) {
            snprintf(nm, sizeof nm, "V_peak[%s]", s->prof[k].name);
            add_con(s, SZ_VPEAK, k, nm);
        }
        if (lim->I_peak_max_A > 0) {
            snprintf(nm, sizeof nm, "I_peak[%s]", s->prof[k].name);
            add_con(s, SZ_IPEAK, k, nm);
        }
        if (s->nv == 3) {
            snprintf(nm, sizeof nm, "epigraph[%s]", s->prof[k].name);
            add_con(s, SZ_EPI, k, nm);
        }
    }
}

static void add_constraints(vc_sizing *s)
{
    const vc_sizing_limits *lim = &s->lim;
    add_con(s, SZ_WIDTH, -1, "width");
    add_con(s, SZ_MASS, -1, "mass");
    if (lim->underhung && s->p.magnet_height_m > 0)
        add_con(s, SZ_UNDERHANG, -1, "underhang");
    if (lim->magnet_mass_max_kg > 0)
        add_con(s, SZ_MAGNET_MASS, -1, "magnet_mass");
    if (lim->kf_stroke_min > 0)
        add_con(s, SZ_KF_STROKE, -1, "kf_stroke");
    add_profile_cons(s, lim);
}

vc_status vc_sizing_new(const vc_actuator_params *p, const vc_sizing_profile *profiles,
                        int n_profiles, const vc_sizing_limits *lim, vc_sizing **out,
                        vc_error *err)
{
    *out = NULL;
    if (n_profiles < 1 || n_profiles > VC_SIZING_MAX_PROFILES)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "sizing needs 1 to %d profiles (got %d)",
                            VC_SIZING_MAX_PROFILES, n_profiles);
    if (!(lim->h_b_lo > 0 && lim->h_b_lo < lim->h_b_hi && lim->l_b_lo > 0 && lim->l_b_lo < lim->l_b_hi))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "sizing bounds must satisfy 0 < min < max");
    if (!(lim->mass_max_kg > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "limits.mass_max must be positive");
    vc_sizing *s = calloc(1, sizeof *s);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    s->p = *p;
    s->p.turns = 0; /* continuous N = fill h_b l_b / A_wire: N is chosen after the geometry */
    s->p.turns_floor = 0;
    s->lim = *lim;
    s->stroke_m = fmax(lim->stroke_m, 0);
    vc_status st = VC_OK;
    for (int k = 0; k < n_profiles && st == VC_OK; k++) {
        st = load_profile(s, &profiles[k], k, err);
        s->np = k + 1; /* what vc_sizing_free must release */
    }
    if (lim->stroke_m <= 0)
        s->stroke_m = s->stroke_v_m;
    if (lim->underhung) { /* the layout follows the magnets (actuator.h) */
        s->p.centred = 1;
        s->p.stroke_m = s->stroke_m;
        s->p.overhang_m = lim->overhang_m;
    } else {
        s->p.stroke_m = 0;
    }
    s->nv = (lim->objective == VC_OBJ_MAX && n_profiles > 1) ? 3 : 2;
    if (st == VC_OK)
        st = set_bounds(s, err);
    if (st != VC_OK) {
        vc_sizing_free(&s);
        return st;
    }
    add_constraints(s);
    /* Objective scale: the total energy at the middle of the box. */
    s->E_scale = 1;
    vc_sizing_point pt;
    st = vc_sizing_point_eval(s, 0.5 * (lim->h_b_lo + s->h_hi_eff), 0.5 * (lim->l_b_lo + s->l_hi_eff),
                              &pt, err);
    if (st != VC_OK) {
        vc_sizing_free(&s);
        return st;
    }
    s->E_scale = pt.E_total_J > 0 ? pt.E_total_J : 1;
    *out = s;
    return VC_OK;
}

double vc_sizing_stroke(const vc_sizing *s) { return s->stroke_m; }
const vc_actuator_params *vc_sizing_params(const vc_sizing *s) { return &s->p; }

void vc_sizing_set_kf_correction(vc_sizing *s, const vc_kf_correction *c)
{
    s->have_corr = c != NULL;
    if (c)
        s->corr = *c;
}

void vc_sizing_set_box(vc_sizing *s, const double *lo, const double *hi)
{
    s->have_box = lo != NULL && hi != NULL;
    for (int j = 0; s->have_box && j < 3; j++) {
        s->box_lo[j] = lo[j];
        s->box_hi[j] = hi[j];
    }
}

int vc_sizing_n_vars(const vc_sizing *s) { return s->nv; }
int vc_sizing_n_cons(const vc_sizing *s) { return s->nc; }
const char *vc_sizing_con_name(const vc_sizing *s, int i) { return s->con_name[i]; }
int vc_sizing_n_profiles(const vc_sizing *s) { return s->np; }
const char *vc_sizing_profile_name(const vc_sizing *s, int k) { return s->prof[k].name; }
double vc_sizing_E_scale(const vc_sizing *s) { return s->E_scale; }
long vc_sizing_evaluations(const vc_sizing *s) { return s->evals; }
void vc_sizing_reset_evaluations(vc_sizing *s) { s->evals = 0; }

void vc_sizing_bounds(const vc_sizing *s, double *lo, double *hi)
{
    lo[0] = s->lim.h_b_lo * 1e3;
    hi[0] = s->h_hi_eff * 1e3;
    lo[1] = s->lim.l_b_lo * 1e3;
    hi[1] = s->l_hi_eff * 1e3;
    if (s->nv == 3) {
        lo[2] = 0;
        hi[2] = 1e6;
    }
    for (int j = 0; s->have_box && j < 2; j++) {
        lo[j] = fmax(lo[j], s->box_lo[j]);
        hi[j] = fmin(hi[j], s->box_hi[j]);
        if (hi[j] < lo[j]) /* a box outside the bounds: the nearest bound */
            hi[j] = lo[j];
    }
}

void vc_sizing_start(const vc_sizing *s, double h_b_m, double l_b_m, double *z)
{
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    z[0] = fmin(fmax(h_b_m * 1e3, lo[0]), hi[0]);
    z[1] = fmin(fmax(l_b_m * 1e3, lo[1]), hi[1]);
    if (s->nv == 3) {
        vc_sizing_point pt;
        z[2] = 1;
        if (vc_sizing_point_eval(s, z[0] * 1e-3, z[1] * 1e-3, &pt, NULL) == VC_OK)
            z[2] = 1.01 * pt.E_total_J / s->E_scale;
    }
}

/* The round geometry (docs/round.md, "Geometry"): the winding's inner radius (as
 * vc_actuator_round_eval), the gap's outer face, and the room under the coil's centre
 * to the cup's bottom (the pole face's half height plus the magnet under it). */
static double round_r_inner(const vc_design *d)
{
    return d->round.coil_inner_radius_m > 0.0
               ? d->round.coil_inner_radius_m
               : d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m;
}
static double round_r_wall(const vc_design *d) { return d->round.cup_radius_m - d->round.cup_wall_m; }
static double round_bottom_room(const vc_design *d)
{
    return 0.5 * d->round.pole_thickness_m + d->round.magnet_thickness_m;
}

static vc_dual field_dual(const vc_actuator *a, const vc_actuator *dh, const vc_actuator *dl,
                          size_t off)
{
    return (vc_dual){*(const double *)((const char *)a + off),
                     *(const double *)((const char *)dh + off),
                     *(const double *)((const char *)dl + off)};
}
#define FD(field) field_dual(&a, &dh, &dl, offsetof(vc_actuator, field))

/* Everything one evaluation needs, as duals in (h_b, l_b) metres. */
typedef struct {
    vc_dual R, Kf, L, m, RK2, den; /* den = 2 l B A_b: F_act / den is the bundle density */
    vc_dual hm, mmag;              /* magnet height and the four magnets' mass */
} sz_state;

static vc_status round_state_at(const vc_sizing *s, double H, double depth, sz_state *st,
                                vc_actuator *act, vc_error *err);

static vc_status state_at(const vc_sizing *s, double hb, double lb, sz_state *st, vc_actuator *act,
                          vc_error *err)
{
    if (s->round)
        return round_state_at(s, hb, lb, st, act, err);
    vc_actuator a, dh, dl;
    vc_status r = vc_actuator_eval(&s->p, hb, lb, &a, &dh, &dl, err);
    if (r != VC_OK)
        return r;
    st->R = FD(R_ohm);
    st->Kf = FD(Kf_N_per_A);
    st->L = FD(L_H);
    st->m = FD(mass_kg);
    st->RK2 = FD(R_over_Kf2);
    st->den = vc_dual_mul(vc_dual_scale(FD(B_T), 2 * s->p.length_m), FD(A_bundle_m2));
    st->hm = FD(magnet_height_m);
    st->mmag = FD(magnet_mass_kg);
    if (s->have_corr) { /* Kf and B times c0 + g . (x - x0) */
        const vc_kf_correction *c = &s->corr;
        vc_dual k = {c->c0 + c->dc_dh_per_m * (hb - c->h0_m) + c->dc_dl_per_m * (lb - c->l0_m),
                     c->dc_dh_per_m, c->dc_dl_per_m};
        if (!(k.v > 0))
            return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                                "Kf correction %g <= 0 at h_b = %g mm, l_b = %g mm", k.v, hb * 1e3,
                                lb * 1e3);
        st->Kf = vc_dual_mul(st->Kf, k);
        st->den = vc_dual_mul(st->den, k);
        st->RK2 = vc_dual_div(st->RK2, vc_dual_mul(k, k));
        a.Kf_N_per_A = st->Kf.v;
        a.B_T *= k.v;
        a.R_over_Kf2 = st->RK2.v;
        a.i_per_N_A = 1 / st->Kf.v;
    }
    if (act)
        *act = a;
    return VC_OK;
}

/* E_j = R/Kf^2 (I_FF - 2 m I_FG + m^2 I_GG). */
static vc_dual energy(const sz_state *st, const sz_profile *q)
{
    vc_dual m = st->m;
    vc_dual Q = vc_dual_add(vc_dual_sub(vc_dual_const(q->IFF), vc_dual_scale(m, 2 * q->IFG)),
                            vc_dual_scale(vc_dual_mul(m, m), q->IGG));
    return vc_dual_mul(st->RK2, Q);
}

/* F_act at sample i times sw[i]: over Kf, the current there with Kf(x(t)). */
static vc_dual f_act(const sz_state *st, const sz_profile *q, int i)
{
    return vc_dual_scale(vc_dual_sub(vc_dual_const(q->F[i]), vc_dual_scale(st->m, q->G[i])), q->sw[i]);
}

/* Largest |F_act| over the samples, as a dual at the arg max (a generalised gradient). */
static vc_dual fact_peak(const sz_state *st, const sz_profile *q)
{
    int best = 0;
    double bv = -1;
    for (int i = 0; i < q->n; i++) {
        double v = fabs(q->F[i] - st->m.v * q->G[i]) * q->sw[i];
        if (v > bv) {
            bv = v;
            best = i;
        }
    }
    return vc_dual_abs(f_act(st, q, best));
}

/* V = R i + L di/dt + Kf u with i = F_act / Kf (eq. 4), largest |V| over the samples.
 * u is the velocity along the force; the profile's v is along the press and F_act
 * pushes against it (profiles.h), so u = -v: a coil resisting a press brakes
 * (the paper's 3.2 "braking mode", V and i of opposite sign). */
static vc_dual voltage(const sz_state *st, const sz_profile *q, int i)
{
    /* with Kf(x) = Kf / sw: i = sw F_act / Kf, the back-EMF Kf v / sw; L di/dt takes the
     * force's rate at the sample's Kf (the rate of Kf(x(t)) itself is left out: Kf
     * changes over the travel's millimetres, the force over the control period) */
    vc_dual fa = f_act(st, q, i);
    vc_dual dfa = vc_dual_scale(vc_dual_sub(vc_dual_const(q->dF[i]), vc_dual_scale(st->m, q->dG[i])),
                                q->sw[i]);
    vc_dual Ri = vc_dual_div(vc_dual_mul(st->R, fa), st->Kf);
    vc_dual Ldi = vc_dual_div(vc_dual_mul(st->L, dfa), st->Kf);
    return vc_dual_sub(vc_dual_add(Ri, Ldi), vc_dual_scale(st->Kf, q->v[i] / q->sw[i]));
}

static vc_dual voltage_peak(const sz_state *st, const sz_profile *q)
{
    int best = 0;
    double bv = -1;
    double rk = st->R.v / st->Kf.v, lk = st->L.v / st->Kf.v, m = st->m.v;
    for (int i = 0; i < q->n; i++) {
        double V = q->sw[i] * (rk * (q->F[i] - m * q->G[i]) + lk * (q->dF[i] - m * q->dG[i])) -
                   st->Kf.v * q->v[i] / q->sw[i];
        if (fabs(V) > bv) {
            bv = fabs(V);
            best = i;
        }
    }
    return vc_dual_abs(voltage(st, q, best));
}

vc_status vc_sizing_point_eval(const vc_sizing *s, double h_b_m, double l_b_m,
                               vc_sizing_point *pt, vc_error *err)
{
    memset(pt, 0, sizeof *pt);
    sz_state st;
    vc_status r = state_at(s, h_b_m, l_b_m, &st, &pt->act, err);
    if (r != VC_OK)
        return r;
    pt->h_b_m = h_b_m;
    pt->l_b_m = l_b_m;
    double total = 0;
    for (int k = 0; k < s->np; k++) {
        const sz_profile *q = &s->prof[k];
        double E = energy(&st, q).v;
        pt->E_j_J[k] = E;
        pt->P_j_mean_W[k] = q->T > 0 ? E / q->T : 0;
        pt->j_peak_A_per_m2[k] = fact_peak(&st, q).v / st.den.v;
        double Q = E / st.RK2.v;
        pt->j_rms_A_per_m2[k] = q->T > 0 ? sqrt(fmax(Q, 0) / q->T) / st.den.v : 0;
        if (s->lim.objective == VC_OBJ_MAX)
            total = fmax(total, E);
        else
            total += (s->lim.objective == VC_OBJ_WEIGHTED ? q->weight : 1.0) * E;
    }
    pt->E_total_J = total;
    return VC_OK;
}

/* The scaled objective and its gradient (mm). */
static void objective(const vc_sizing *s, const vc_dual *E, const double *z, double *f, double *grad)
{
    const double mm = 1e-3, Es = s->E_scale;
    if (s->nv == 3) { /* epigraph: minimise t */
        if (f)
            *f = z[2];
        if (grad) {
            grad[0] = grad[1] = 0;
            grad[2] = 1;
        }
        return;
    }
    vc_dual obj = vc_dual_const(0);
    for (int k = 0; k < s->np; k++) {
        double w = s->lim.objective == VC_OBJ_WEIGHTED ? s->prof[k].weight : 1.0;
        obj = vc_dual_add(obj, vc_dual_scale(E[k], w));
    }
    if (s->lim.objective == VC_OBJ_MAX) /* one profile: max = the value */
        obj = E[0];
    if (f)
        *f = obj.v / Es;
    if (grad) {
        grad[0] = obj.h * mm / Es;
        grad[1] = obj.l * mm / Es;
    }
}

/* Constraint i, scaled to order one, as a dual in (h_b, l_b) metres; *gt its
 * derivative in the epigraph variable. */
static vc_dual constraint(const vc_sizing *s, const sz_state *st, const vc_dual *E, const double *z,
                          int i, double *gt)
{
    const double mm = 1e-3;
    const vc_sizing_limits *lim = &s->lim;
    const sz_profile *q = s->con_prof[i] >= 0 ? &s->prof[s->con_prof[i]] : NULL;
    double hb = z[0] * mm, lb = z[1] * mm;
    vc_dual one = vc_dual_const(1);
    *gt = 0;
    switch ((sz_con_kind)s->con_kind[i]) {
    case SZ_WIDTH: {
        /* 2 D + l_b + 2 g <= w with D >= D_min (auto D) or D fixed, in mm */
        double D = s->p.magnet_thickness_m > 0 ? s->p.magnet_thickness_m : lim->magnet_min_m;
        return (vc_dual){(2 * D + lb + 2 * s->p.clearance_m - s->p.width_m) / mm, 0, 1 / mm};
    }
    case SZ_MASS:
        return vc_dual_sub(vc_dual_scale(st->m, 1 / lim->mass_max_kg), one);
    case SZ_JPEAK:
        return vc_dual_sub(vc_dual_scale(vc_dual_div(fact_peak(st, q), st->den),
                                         1 / lim->j_peak_max_A_per_m2), one);
    case SZ_JRMS: {
        vc_dual Q = vc_dual_div(E[s->con_prof[i]], st->RK2);
        vc_dual rms = vc_dual_sqrt(vc_dual_scale(Q, 1 / q->T));
        return vc_dual_sub(vc_dual_scale(vc_dual_div(rms, st->den), 1 / lim->j_rms_max_A_per_m2), one);
    }
    case SZ_VPEAK:
        return vc_dual_sub(vc_dual_scale(voltage_peak(st, q), 1 / lim->V_peak_max_V), one);
    case SZ_IPEAK:
        return vc_dual_sub(vc_dual_scale(vc_dual_div(fact_peak(st, q), st->Kf), 1 / lim->I_peak_max_A),
                           one);
    case SZ_EPI:
        *gt = -1;
        return vc_dual_sub(vc_dual_scale(E[s->con_prof[i]], 1 / s->E_scale), vc_dual_const(z[2]));
    case SZ_UNDERHANG: /* h_b + 2 stroke + 2 overhang <= h_m (fixed), in mm */
        return (vc_dual){(vc_actuator_layout_magnet_height(hb, s->stroke_m, lim->overhang_m) - st->hm.v) / mm,
                         1 / mm, 0};
    case SZ_MAGNET_MASS:
        return vc_dual_sub(vc_dual_scale(st->mmag, 1 / lim->magnet_mass_max_kg), one);
    case SZ_RADIAL: { /* r_inner + depth + clearance <= r_wall, in mm */
        const vc_design *d = &s->d;
        return (vc_dual){(round_r_inner(d) + lb + d->coil.clearance_m - round_r_wall(d)) / mm, 0,
                         1 / mm};
    }
    case SZ_HEIGHT: /* H / 2 + stroke <= h_pole / 2 + t_magnet, in mm */
        return (vc_dual){(0.5 * hb + s->stroke_m - round_bottom_room(&s->d)) / mm, 0.5 / mm, 0};
    case SZ_KF_STROKE: { /* 1 - r / r_min <= 0, r the correction's linear model (1: none) */
        const vc_kf_correction *k = &s->corr;
        if (!s->have_corr || !(k->r0 > 0))
            return vc_dual_const(1 - 1 / lim->kf_stroke_min);
        vc_dual r = {k->r0 + k->dr_dh_per_m * (hb - k->h0_m) + k->dr_dl_per_m * (lb - k->l0_m),
                     k->dr_dh_per_m, k->dr_dl_per_m};
        return vc_dual_sub(one, vc_dual_scale(r, 1 / lim->kf_stroke_min));
    }
    }
    return vc_dual_const(0);
}

vc_status vc_sizing_eval(vc_sizing *s, const double *z, double *f, double *grad, double *c,
                         double *jac, vc_error *err)
{
    s->evals++;
    sz_state st;
    vc_status r = state_at(s, z[0] * 1e-3, z[1] * 1e-3, &st, NULL, err);
    if (r != VC_OK)
        return r;
    const double mm = 1e-3; /* d/dz = d/dx * 1 mm */
    int nv = s->nv;
    vc_dual E[VC_SIZING_MAX_PROFILES];
    for (int k = 0; k < s->np; k++)
        E[k] = energy(&st, &s->prof[k]);
    if (f || grad)
        objective(s, E, z, f, grad);
    for (int i = 0; (c || jac) && i < s->nc; i++) {
        double gt;
        vc_dual g = constraint(s, &st, E, z, i, &gt);
        if (c)
            c[i] = g.v;
        if (jac) {
            jac[i * nv + 0] = g.h * mm;
            jac[i * nv + 1] = g.l * mm;
            if (nv == 3)
                jac[i * nv + 2] = gt;
        }
    }
    return VC_OK;
}

/* The KKT check's rows: active constraint gradients, then active bound normals
 * (lower: -e_j, upper: +e_j); idx[k] is the constraint (or nc + variable). */
typedef struct {
    int nr, nv;
    double rows[VC_SIZING_MAX_CONS + 6][3];
    int idx[VC_SIZING_MAX_CONS + 6], use[VC_SIZING_MAX_CONS + 6];
    double lam[VC_SIZING_MAX_CONS + 6];
} kkt_rows;

static void active_rows(const vc_sizing *s, const double *z, const double *c, const double *J,
                        vc_solve_result *r, kkt_rows *A)
{
    int nv = s->nv, nc = s->nc;
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    A->nr = 0;
    A->nv = nv;
    r->max_violation = 0;
    for (int i = 0; i < nc; i++) {
        r->c[i] = c[i];
        r->lambda[i] = 0;
        if (c[i] > r->max_violation)
            r->max_violation = c[i];
        if (c[i] > -1e-6) {
            for (int j = 0; j < nv; j++)
                A->rows[A->nr][j] = J[i * nv + j];
            A->idx[A->nr++] = i;
        }
    }
    for (int j = 0; j < nv; j++) {
        double tol = 1e-7 * fmax(1, fabs(hi[j] - lo[j]));
        if (z[j] - lo[j] < tol || hi[j] - z[j] < tol) {
            for (int k = 0; k < nv; k++)
                A->rows[A->nr][k] = (k == j) ? (z[j] - lo[j] < tol ? -1.0 : 1.0) : 0.0;
            A->idx[A->nr++] = nc + j;
        }
    }
    for (int k = 0; k < A->nr; k++)
        A->use[k] = 1;
}

/* Least squares min |g + A_used^T lambda| (truncated SVD; GSL's needs rows >=
 * columns, so zero rows pad a degenerate active set without changing the
 * solution). */
static vc_status lsq_multipliers(const double *g, kkt_rows *A, vc_error *err)
{
    int nu = 0, nv = A->nv;
    for (int k = 0; k < A->nr; k++) {
        nu += A->use[k];
        A->lam[k] = 0;
    }
    if (nu == 0)
        return VC_OK;
    size_t nrow = (size_t)(nu > nv ? nu : nv);
    gsl_matrix *X = gsl_matrix_calloc(nrow, (size_t)nu);
    gsl_vector *y = gsl_vector_calloc(nrow), *b = gsl_vector_alloc((size_t)nu);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)nu, (size_t)nu);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc(nrow, (size_t)nu);
    vc_status st = VC_OK;
    if (!X || !y || !b || !cov || !w) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int j = 0; j < nv; j++) {
        gsl_vector_set(y, (size_t)j, -g[j]);
        int col = 0;
        for (int k = 0; k < A->nr; k++)
            if (A->use[k])
                gsl_matrix_set(X, (size_t)j, (size_t)col++, A->rows[k][j]);
    }
    double chisq;
    size_t rank;
    gsl_multifit_linear_tsvd(X, y, 1e-12, b, cov, &chisq, &rank, w);
    int col = 0;
    for (int k = 0; k < A->nr; k++)
        if (A->use[k])
            A->lam[k] = gsl_vector_get(b, (size_t)col++);
done:
    gsl_matrix_free(X);
    gsl_vector_free(y);
    gsl_vector_free(b);
    gsl_matrix_free(cov);
    if (w)
        gsl_multifit_linear_free(w);
    return st;
}

/* Least-squares multipliers on the active set: minimise |grad f + A^T lambda| where
 * A holds the active constraint gradients and active bound normals; drop negative
 * multipliers and repeat (at most as many rounds as rows). */
vc_status vc_sizing_kkt(vc_sizing *s, const double *z, vc_solve_result *r, vc_error *err)
{
    int nv = s->nv, nc = s->nc;
    double g[3], c[VC_SIZING_MAX_CONS], J[VC_SIZING_MAX_CONS * 3];
    vc_status st = vc_sizing_eval(s, z, NULL, g, c, J, err);
    if (st != VC_OK)
        return st;
    s->evals--; /* bookkeeping, not a solver evaluation */
    kkt_rows A;
    active_rows(s, z, c, J, r, &A);
    double gn = sqrt(g[0] * g[0] + g[1] * g[1] + (nv == 3 ? g[2] * g[2] : 0));
    for (int round = 0; round <= A.nr; round++) {
        st = lsq_multipliers(g, &A, err);
        if (st != VC_OK)
            return st;
        int dropped = 0;
        for (int k = 0; k < A.nr; k++)
            if (A.use[k] && A.lam[k] < -1e-12 * (gn + 1)) {
                A.use[k] = 0;
                dropped = 1;
            }
        if (!dropped)
            break;
    }
    double res[3] = {g[0], g[1], nv == 3 ? g[2] : 0};
    for (int k = 0; k < A.nr; k++) {
        if (!A.use[k])
            continue;
        for (int j = 0; j < nv; j++)
            res[j] += A.lam[k] * A.rows[k][j];
        if (A.idx[k] < nc)
            r->lambda[A.idx[k]] = A.lam[k];
    }
    double rn = sqrt(res[0] * res[0] + res[1] * res[1] + res[2] * res[2]);
    r->kkt_residual = gn > 0 ? rn / gn : rn;
    return VC_OK;
}

/* ---- the round coil (docs/round.md, "Sizing") ---- */

int vc_sizing_is_round(const vc_sizing *s) { return s->round; }

/* The winding and the circuit at (H, depth) as duals in (H, depth): E_j = R F_act^2 / Bl^2
 * (paper eqs. 4-5 with Kf = Bl), the bundle density N i / (depth H) = F_act / den with
 * den = Bl depth H / N. L from lim.round_L0_H scaled as N^2 (0 without it). */
static vc_status round_state_at(const vc_sizing *s, double H, double depth, sz_state *st,
                                vc_actuator *act, vc_error *err)
{
    vc_actuator_round w, wd, wh;
    vc_actuator_round_circuit c, cd, ch;
    vc_status r = vc_actuator_round_eval(&s->d, depth, H, 1, &w, &wd, &wh, err);
    if (r == VC_OK)
        r = vc_actuator_round_circuit_eval(&s->d, depth, H, &w, &wd, &wh, &c, &cd, &ch, err);
    if (r != VC_OK)
        return r;
    memset(st, 0, sizeof *st);
    st->R = (vc_dual){w.R_ohm, wh.R_ohm, wd.R_ohm};
    if (s->lim.round_L0_H > 0) { /* L = L0 (N / N0)^2 (docs/round.md, "Sizing") */
        vc_dual n = vc_dual_scale((vc_dual){w.N, wh.N, wd.N}, 1 / s->lim.round_L0_turns);
        st->L = vc_dual_scale(vc_dual_mul(n, n), s->lim.round_L0_H);
    }
    st->Kf = (vc_dual){c.Bl_N_per_A, ch.Bl_N_per_A, cd.Bl_N_per_A};
    st->m = (vc_dual){w.mass_kg, wh.mass_kg, wd.mass_kg};
    st->RK2 = vc_dual_div(st->R, vc_dual_mul(st->Kf, st->Kf));
    vc_dual N = {w.N, wh.N, wd.N}, Ab = {w.A_bundle_m2, wh.A_bundle_m2, wd.A_bundle_m2};
    st->den = vc_dual_div(vc_dual_mul(st->Kf, Ab), N);
    double k_v = 1;
    if (s->have_corr) { /* Bl times c0 + g . (x - x0): the FEM-in-the-loop surrogate */
        const vc_kf_correction *cr = &s->corr;
        vc_dual k = {cr->c0 + cr->dc_dh_per_m * (H - cr->h0_m) + cr->dc_dl_per_m * (depth - cr->l0_m),
                     cr->dc_dh_per_m, cr->dc_dl_per_m};
        if (!(k.v > 0))
            return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                                "Bl correction %g <= 0 at height %g mm, depth %g mm", k.v, H * 1e3,
                                depth * 1e3);
        st->Kf = vc_dual_mul(st->Kf, k);
        st->den = vc_dual_mul(st->den, k);
        st->RK2 = vc_dual_div(st->R, vc_dual_mul(st->Kf, st->Kf));
        k_v = k.v;
    }
    if (act) {
        memset(act, 0, sizeof *act);
        act->B_T = c.B_gap_T * k_v;
        act->N = w.N;
        act->A_bundle_m2 = w.A_bundle_m2;
        act->A_wire_m2 = w.A_wire_m2;
        act->l_turn_m = w.l_turn_m;
        act->wire_length_m = w.wire_length_m;
        act->R_ohm = w.R_ohm;
        act->mass_cu_kg = w.mass_cu_kg;
        act->mass_kg = w.mass_kg;
        act->Kf_N_per_A = st->Kf.v;
        act->L_H = st->L.v;
        act->R_over_Kf2 = st->RK2.v;
        act->i_per_N_A = 1 / st->Kf.v;
        act->i_design_A = s->d.coil.j_design_A_per_m2 * w.A_bundle_m2 / w.N;
    }
    return VC_OK;
}

vc_status vc_sizing_new_round(const vc_design *d, const vc_sizing_profile *profiles,
                              int n_profiles, const vc_sizing_limits *lim, vc_sizing **out,
                              vc_error *err)
{
    *out = NULL;
    if (n_profiles < 1 || n_profiles > VC_SIZING_MAX_PROFILES)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "sizing needs 1 to %d profiles (got %d)",
                            VC_SIZING_MAX_PROFILES, n_profiles);
    if (!(lim->mass_max_kg > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "limits.mass_max must be positive");
    if (lim->V_peak_max_V > 0 && !(lim->round_L0_H > 0 && lim->round_L0_turns > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round sizing: limits.voltage_peak_max needs the coil's L "
                            "(round_L0_H, round_L0_turns: the app takes the FEM's Le)");
    vc_sizing *s = calloc(1, sizeof *s);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    s->round = 1;
    s->d = *d;
    s->d.coil.turns = 0; /* continuous N from the fill: N is chosen after the geometry */
    s->lim = *lim;
    s->lim.underhung = 0;
    s->lim.magnet_mass_max_kg = 0;
    vc_status st = VC_OK;
    for (int k = 0; k < n_profiles && st == VC_OK; k++) {
        st = load_profile(s, &profiles[k], k, err);
        s->np = k + 1;
    }
    s->stroke_m = lim->stroke_m > 0 ? lim->stroke_m : s->stroke_v_m;
    s->nv = (lim->objective == VC_OBJ_MAX && n_profiles > 1) ? 3 : 2;
    /* the domain: depth up to the wall (the radial row keeps the clearance), the
     * coil no longer than the room from the cup's bottom to the pole face's top */
    double room_r = round_r_wall(d) - round_r_inner(d);
    s->lim.h_b_lo = 1e-3;
    /* at least one wire across and two turns at the shortest height */
    double Aw = 0.25 * VC_PI * d->coil.wire_diameter_m * d->coil.wire_diameter_m;
    s->lim.l_b_lo = fmax(d->coil.wire_diameter_m,
                         d->coil.fill_factor > 0 ? 2 * Aw / (d->coil.fill_factor * s->lim.h_b_lo) : 0);
    s->lim.h_b_hi = 2 * round_bottom_room(d);
    s->lim.l_b_hi = room_r;
    s->h_hi_eff = lim->h_b_max_m > 0 ? fmin(s->lim.h_b_hi, lim->h_b_max_m) : s->lim.h_b_hi;
    s->l_hi_eff = s->lim.l_b_hi;
    if (st == VC_OK && !(room_r > s->lim.l_b_lo && s->h_hi_eff > s->lim.h_b_lo))
        st = vc_error_set(err, VC_ERR_CHECK, NULL, 0,
                          "no room: the gap leaves %.4g mm for the winding, the cup %.4g mm for "
                          "its height", room_r * 1e3, s->h_hi_eff * 1e3);
    if (st != VC_OK) {
        vc_sizing_free(&s);
        return st;
    }
    add_con(s, SZ_RADIAL, -1, "radial");
    add_con(s, SZ_HEIGHT, -1, "height");
    add_con(s, SZ_MASS, -1, "mass");
    add_profile_cons(s, lim);
    s->E_scale = 1;
    vc_sizing_point pt;
    st = vc_sizing_point_eval(s, 0.5 * (s->lim.h_b_lo + s->h_hi_eff),
                              0.5 * (s->lim.l_b_lo + s->l_hi_eff), &pt, err);
    if (st != VC_OK) {
        vc_sizing_free(&s);
        return st;
    }
    s->E_scale = pt.E_total_J > 0 ? pt.E_total_J : 1;
    *out = s;
    return VC_OK;
}
