/* actuator.c - analytic voice-coil model with forward-mode derivatives.
 *
 * Every output is computed together with its partial derivatives with respect to
 * h_b and l_b (a dual number with two tangents), so the optimiser gets exact
 * gradients and each formula is written once. */
#include "actuator/actuator.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "core/consts.h"
#include "core/dual.h"

static const char *const FIELD_NAMES[] = {
    "e_m", "D_m", "width_margin_m", "B_T", "N", "A_bundle_m2", "A_wire_m2", "l_turn_m",
    "wire_length_m", "R_ohm", "mass_cu_kg", "mass_kg", "Kf_N_per_A", "L_H", "R_over_Kf2",
    "i_per_N_A", "i_design_A", "j_wire_design_A_per_m2", "window_m", "magnet_height_m",
    "underhang_m", "support_mass_kg", "magnet_mass_kg",
};
_Static_assert(sizeof FIELD_NAMES / sizeof FIELD_NAMES[0] == VC_ACTUATOR_NFIELDS,
               "one name per vc_actuator field");

const char *vc_actuator_field_name(int k)
{
    return (k >= 0 && k < VC_ACTUATOR_NFIELDS) ? FIELD_NAMES[k] : "?";
}

void vc_actuator_params_from_design(const vc_design *d, vc_actuator_params *p, double *h_b_m,
                                    double *l_b_m)
{
    memset(p, 0, sizeof *p);
    p->width_m = d->key.width_m;
    p->clearance_m = d->coil.clearance_m;
    p->length_m = d->coil.length_m;
    p->window_m = d->coil.window_m;
    p->fill_factor = d->coil.fill_factor;
    p->wire_d_m = d->coil.wire_diameter_m;
    p->turns = d->coil.turns;
    p->turns_floor = 1;
    p->magnet_thickness_m = d->magnet.thickness_m;
    p->br_T = vc_design_magnet_br(d); /* at magnet.temperature */
    p->mu_rec = d->magnet.mu_rec;
    p->flux_factor = d->magnet.flux_factor;
    p->b_formula = d->magnet.b_formula;
    p->rho20_ohm_m = d->wire.resistivity_ohm_m;
    p->alpha_per_K = d->wire.temp_coeff_per_K;
    p->temperature_K = d->coil.temperature_K;
    p->density_kg_per_m3 = d->wire.density_kg_per_m3;
    p->former_mass_kg = d->coil.former_mass_kg;
    p->j_design_A_per_m2 = d->coil.j_design_A_per_m2;
    p->support_density_kg_per_m3 = d->coil.support_density_kg_per_m3;
    p->magnet_height_m = d->magnet.height_m;
    p->magnet_gap_m = d->magnet.gap_m;
    p->overhang_m = d->magnet.overhang_m;
    p->magnet_density_kg_per_m3 = d->magnet.density_kg_per_m3;
    /* The design as written: its own window; the stroke is the profiles' (the
     * sizing sets it), so an auto magnet height here covers the overhang only. */
    p->centred = 0;
    p->stroke_m = 0;
    if (h_b_m)
        *h_b_m = d->coil.height_m;
    if (l_b_m)
        *l_b_m = d->coil.thickness_m;
}

typedef vc_dual dual;
#define dconst vc_dual_const
#define dadd vc_dual_add
#define dsub vc_dual_sub
#define dscale vc_dual_scale
#define dmul vc_dual_mul
#define ddiv vc_dual_div

static void put(vc_actuator *out, vc_actuator *dh, vc_actuator *dl, size_t off, dual x)
{
    *(double *)((char *)out + off) = x.v;
    if (dh)
        *(double *)((char *)dh + off) = x.h;
    if (dl)
        *(double *)((char *)dl + off) = x.l;
}
#define PUT(field, x) put(out, d_hb, d_lb, offsetof(vc_actuator, field), (x))

/* The model's intermediate values as duals in (h_b, l_b), filled step by step. */
typedef struct {
    dual hb, lb, e, D, margin, B, Ab, N, hm, window, lturn, wire_len, R, mcu, msup, m, Kf, L;
} act_state;

/* Gap e, magnet thickness D and the width margin (paper 2.5.1: a 1 mm air gap each
 * side; the width budget 2 D + l_b + 2 g <= w_key, all of it for D by default). */
static vc_status step_width(const vc_actuator_params *p, act_state *s, vc_error *err)
{
    s->e = dadd(s->lb, dconst(2 * p->clearance_m));
    s->D = p->magnet_thickness_m > 0 ? dconst(p->magnet_thickness_m)
                                     : dscale(dsub(dconst(p->width_m), s->e), 0.5);
    if (!(s->D.v > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "no room for the magnets: l_b + 2 g = %g mm fills key.width = %g mm",
                            s->e.v * 1e3, p->width_m * 1e3);
    s->margin = dsub(dconst(p->width_m), dadd(dscale(s->D, 2), s->e));
    if (p->magnet_thickness_m <= 0)
        s->margin = dconst(0); /* exactly zero by construction, rounding aside */
    return VC_OK;
}

/* Gap field. Circuit model: two magnets of thickness D in series with the gap
 * e, ideal iron; Ampere's law H_m 2D + H_g e = 0 and flux continuity
 * B = mu0 mu_rec H_m + Br = mu0 H_g give B = Br / (1 + mu_rec e / (2 D))
 * (e.g. Furlani, Permanent Magnet and Electromechanical Devices, 2001, 4.3).
 * The paper's eq. (6) prints e/D instead. */
static void step_field(const vc_actuator_params *p, act_state *s)
{
    double c = p->b_formula == VC_B_PAPER ? 1.0 : 0.5 * p->mu_rec;
    dual r = dscale(ddiv(s->e, s->D), c);
    s->B = ddiv(dconst(p->flux_factor * p->br_T), dadd(dconst(1), r));
}

/* Turns that fit (fill factor = N A_wire / (h_b l_b)) unless N is given. */
static vc_status step_turns(const vc_actuator_params *p, double Aw, act_state *s, vc_error *err)
{
    s->Ab = dmul(s->hb, s->lb);
    if (p->turns > 0) {
        s->N = dconst(p->turns);
        return VC_OK;
    }
    s->N = dscale(s->Ab, p->fill_factor / Aw);
    if (p->turns_floor)
        s->N = dconst(floor(s->N.v + 1e-9));
    if (!(s->N.v >= 1))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "less than one turn fits in the bundle (%.3g mm2 at fill %.2f, "
                            "wire %.3g mm)",
                            s->Ab.v * 1e6, p->fill_factor, p->wire_d_m * 1e3);
    return VC_OK;
}

/* Magnet height and the window. An underhung coil (e.g. Furlani 2001, 4.5; the
 * paper's "field constant between the magnets", 2.5) keeps each bundle inside
 * its magnet over the stroke: h_m = h_b + 2 stroke + 2 overhang when auto. A
 * centred coil has each bundle's middle at its magnet's middle, window/2 + h_b/2
 * = gap/2 + h_m/2, so the bundle clears each magnet end by (h_m - h_b) / 2. */
double vc_actuator_layout_magnet_height(double h_b_m, double stroke_m, double overhang_m)
{
    return h_b_m + 2 * (stroke_m + overhang_m);
}

double vc_actuator_layout_window(double magnet_gap_m, double magnet_height_m, double h_b_m)
{
    return magnet_gap_m + magnet_height_m - h_b_m;
}

double vc_actuator_layout_iron_height(double magnet_gap_m, double magnet_height_m)
{
    return 2 * magnet_height_m + magnet_gap_m;
}

static vc_status step_layout(const vc_actuator_params *p, act_state *s, vc_error *err)
{
    /* the layout's formulas on dual numbers: h_m and the window are affine in h_b
     * with slope +1 and -1, so each is its value at h_b = 0 plus or minus h_b */
    s->hm = p->magnet_height_m > 0
                ? dconst(p->magnet_height_m)
                : dadd(s->hb, dconst(vc_actuator_layout_magnet_height(0, p->stroke_m, p->overhang_m)));
    s->window = p->centred ? dsub(dadd(dconst(p->magnet_gap_m), s->hm), s->hb) /* _layout_window */
                           : dconst(p->window_m);
    if (!(s->window.v >= 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "a centred coil of h_b = %g mm does not fit magnets of %g mm "
                            "(window %g mm < 0)",
                            s->hb.v * 1e3, s->hm.v * 1e3, s->window.v * 1e3);
    return VC_OK;
}

/* Mean turn through the bundle centrelines (two active sides of length l and two
 * end sides spanning the window plus one bundle height), R at temperature
 * (IEC 60028: rho20 (1 + alpha (T - 20 degC))) and the moving mass. */
static void step_winding(const vc_actuator_params *p, double Aw, act_state *s)
{
    s->lturn = dscale(dadd(dadd(dconst(p->length_m), s->window), s->hb), 2);
    s->wire_len = dmul(s->N, s->lturn);
    double rho = p->rho20_ohm_m * (1 + p->alpha_per_K * (p->temperature_K - VC_T20_K));
    s->R = dscale(s->wire_len, rho / Aw);
    s->mcu = dscale(s->wire_len, p->density_kg_per_m3 * Aw);
    s->msup = dscale(dmul(s->Ab, s->lturn), p->support_density_kg_per_m3);
    s->m = dadd(dadd(s->mcu, s->msup), dconst(p->former_mass_kg));
}

/* Force constant, eq. (7): both bundles, 2 N l of wire in the field. Inductance
 * estimate: the coil's flux crosses the window between the two iron walls; the
 * walls are g_eff = e + 2 D / mu_rec apart magnetically (magnets are nearly air).
 * Energy of H = N i / g_eff in the window and a linear ramp over each bundle gives
 * L' = mu0 N^2 (window + 2 h_b / 3) / g_eff per metre of active length (ideal
 * iron, end turns and return-path reluctance neglected: the FEM gives the real
 * value). */
static void step_kf_l(const vc_actuator_params *p, act_state *s)
{
    s->Kf = dmul(dscale(s->N, 2 * p->length_m), s->B);
    dual geff = dadd(s->e, dscale(s->D, 2 / p->mu_rec));
    dual Lw = dadd(s->window, dscale(s->hb, 2.0 / 3.0));
    s->L = ddiv(dmul(dmul(s->N, s->N), dscale(Lw, VC_MU0 * p->length_m)), geff);
}

static void store(const vc_actuator_params *p, double Aw, const act_state *s, vc_actuator *out,
                  vc_actuator *d_hb, vc_actuator *d_lb)
{
    PUT(e_m, s->e);
    PUT(D_m, s->D);
    PUT(width_margin_m, s->margin);
    PUT(B_T, s->B);
    PUT(N, s->N);
    PUT(A_bundle_m2, s->Ab);
    PUT(A_wire_m2, dconst(Aw));
    PUT(l_turn_m, s->lturn);
    PUT(wire_length_m, s->wire_len);
    PUT(R_ohm, s->R);
    PUT(mass_cu_kg, s->mcu);
    PUT(mass_kg, s->m);
    PUT(Kf_N_per_A, s->Kf);
    PUT(L_H, s->L);
    PUT(R_over_Kf2, ddiv(s->R, dmul(s->Kf, s->Kf)));
    PUT(i_per_N_A, ddiv(dconst(1), s->Kf));
    dual idesign = ddiv(dscale(s->Ab, p->j_design_A_per_m2), s->N);
    PUT(i_design_A, idesign);
    PUT(j_wire_design_A_per_m2, dscale(idesign, 1 / Aw));
    PUT(window_m, s->window);
    PUT(magnet_height_m, s->hm);
    /* zero by construction with an auto magnet height (rounding aside) */
    PUT(underhang_m, p->magnet_height_m > 0
                         ? dsub(dsub(s->hm, s->hb),
                                dconst(vc_actuator_layout_magnet_height(0, p->stroke_m, p->overhang_m)))
                         : dconst(0));
    PUT(support_mass_kg, s->msup);
    PUT(magnet_mass_kg,
        dscale(dmul(s->D, s->hm), 4 * p->length_m * p->magnet_density_kg_per_m3));
}

vc_status vc_actuator_eval(const vc_actuator_params *p, double h_b_m, double l_b_m,
                           vc_actuator *out, vc_actuator *d_hb, vc_actuator *d_lb, vc_error *err)
{
    if (!(h_b_m > 0) || !(l_b_m > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "coil bundle must have positive size (h_b = %g mm, l_b = %g mm)",
                            h_b_m * 1e3, l_b_m * 1e3);
    if (!(p->wire_d_m > 0) || !(p->length_m > 0) || !(p->br_T > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "wire diameter, active length and Br must be positive");
    memset(out, 0, sizeof *out);
    if (d_hb)
        memset(d_hb, 0, sizeof *d_hb);
    if (d_lb)
        memset(d_lb, 0, sizeof *d_lb);
    act_state s;
    memset(&s, 0, sizeof s);
    s.hb = (dual){h_b_m, 1, 0};
    s.lb = (dual){l_b_m, 0, 1};
    double Aw = VC_PI * p->wire_d_m * p->wire_d_m / 4;
    vc_status st = step_width(p, &s, err);
    if (st == VC_OK) {
        step_field(p, &s);
        st = step_turns(p, Aw, &s, err);
    }
    if (st == VC_OK)
        st = step_layout(p, &s, err);
    if (st != VC_OK)
        return st;
    step_winding(p, Aw, &s);
    step_kf_l(p, &s);
    store(p, Aw, &s, out, d_hb, d_lb);
    return VC_OK;
}

void vc_actuator_current_density(const vc_actuator *a, double i_A, double *j_bundle_A_per_m2,
                                 double *j_wire_A_per_m2)
{
    if (j_bundle_A_per_m2)
        *j_bundle_A_per_m2 = a->N * i_A / a->A_bundle_m2;
    if (j_wire_A_per_m2)
        *j_wire_A_per_m2 = i_A / a->A_wire_m2;
}
