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
    "i_per_N_A", "i_design_A", "j_wire_design_A_per_m2",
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
    p->br_T = d->magnet.br_T;
    p->mu_rec = d->magnet.mu_rec;
    p->flux_factor = d->magnet.flux_factor;
    p->b_formula = d->magnet.b_formula;
    p->rho20_ohm_m = d->wire.resistivity_ohm_m;
    p->alpha_per_K = d->wire.temp_coeff_per_K;
    p->temperature_K = d->coil.temperature_K;
    p->density_kg_per_m3 = d->wire.density_kg_per_m3;
    p->former_mass_kg = d->coil.former_mass_kg;
    p->j_design_A_per_m2 = d->coil.j_design_A_per_m2;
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

    dual hb = {h_b_m, 1, 0};
    dual lb = {l_b_m, 0, 1};
    double g = p->clearance_m;

    /* Gap between magnet faces (paper 2.5.1: a 1 mm air gap each side). */
    dual e = dadd(lb, dconst(2 * g));
    /* Magnet thickness: the width budget 2 D + l_b + 2 g <= w_key, all of it by default. */
    dual D = p->magnet_thickness_m > 0 ? dconst(p->magnet_thickness_m)
                                       : dscale(dsub(dconst(p->width_m), e), 0.5);
    if (!(D.v > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "no room for the magnets: l_b + 2 g = %g mm fills key.width = %g mm",
                            e.v * 1e3, p->width_m * 1e3);
    dual margin = dsub(dconst(p->width_m), dadd(dscale(D, 2), e));
    if (p->magnet_thickness_m <= 0)
        margin = dconst(0); /* exactly zero by construction, rounding aside */

    /* Gap field. Circuit model: two magnets of thickness D in series with the gap
     * e, ideal iron; Ampere's law H_m 2D + H_g e = 0 and flux continuity
     * B = mu0 mu_rec H_m + Br = mu0 H_g give B = Br / (1 + mu_rec e / (2 D))
     * (e.g. Furlani, Permanent Magnet and Electromechanical Devices, 2001, 4.3).
     * The paper's eq. (6) prints e/D instead. */
    double c = p->b_formula == VC_B_PAPER ? 1.0 : 0.5 * p->mu_rec;
    dual r = dscale(ddiv(e, D), c);
    dual B = ddiv(dconst(p->flux_factor * p->br_T), dadd(dconst(1), r));

    dual Ab = dmul(hb, lb);
    double Aw = VC_PI * p->wire_d_m * p->wire_d_m / 4;
    dual N;
    if (p->turns > 0) {
        N = dconst(p->turns);
    } else {
        /* Turns that fit: fill factor = N A_wire / (h_b l_b). */
        N = dscale(Ab, p->fill_factor / Aw);
        if (p->turns_floor)
            N = dconst(floor(N.v + 1e-9));
        if (!(N.v >= 1))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "less than one turn fits in the bundle (%.3g mm2 at fill %.2f, "
                                "wire %.3g mm)",
                                Ab.v * 1e6, p->fill_factor, p->wire_d_m * 1e3);
    }
    /* Mean turn through the bundle centrelines: two active sides of length l and
     * two end sides spanning the window plus one bundle height. */
    dual lturn = dscale(dadd(dconst(p->length_m + p->window_m), hb), 2);
    dual wire_len = dmul(N, lturn);
    /* rho(T) = rho20 (1 + alpha (T - 20 degC)) (IEC 60028). */
    double rho = p->rho20_ohm_m * (1 + p->alpha_per_K * (p->temperature_K - VC_T20_K));
    dual R = dscale(wire_len, rho / Aw);
    dual mcu = dscale(wire_len, p->density_kg_per_m3 * Aw);
    dual m = dadd(mcu, dconst(p->former_mass_kg));
    /* Force constant, eq. (7): both bundles, 2 N l of wire in the field. */
    dual Kf = dmul(dscale(N, 2 * p->length_m), B);
    /* Inductance estimate: the coil's flux crosses the window between the two iron
     * walls; the walls are g_eff = e + 2 D / mu_rec apart magnetically (magnets are
     * nearly air). Energy of H = N i / g_eff in the window and a linear ramp over
     * each bundle gives L' = mu0 N^2 (window + 2 h_b / 3) / g_eff per metre of
     * active length (ideal iron, end turns and return-path reluctance neglected:
     * the FEM gives the real value). */
    dual geff = dadd(e, dscale(D, 2 / p->mu_rec));
    dual Lw = dadd(dconst(p->window_m), dscale(hb, 2.0 / 3.0));
    dual L = ddiv(dmul(dmul(N, N), dscale(Lw, VC_MU0 * p->length_m)), geff);
    dual RK = ddiv(R, dmul(Kf, Kf));
    dual i1 = ddiv(dconst(1), Kf);
    dual idesign = ddiv(dscale(Ab, p->j_design_A_per_m2), N);
    dual jw = dscale(idesign, 1 / Aw);

    PUT(e_m, e);
    PUT(D_m, D);
    PUT(width_margin_m, margin);
    PUT(B_T, B);
    PUT(N, N);
    PUT(A_bundle_m2, Ab);
    put(out, d_hb, d_lb, offsetof(vc_actuator, A_wire_m2), dconst(Aw));
    PUT(l_turn_m, lturn);
    PUT(wire_length_m, wire_len);
    PUT(R_ohm, R);
    PUT(mass_cu_kg, mcu);
    PUT(mass_kg, m);
    PUT(Kf_N_per_A, Kf);
    PUT(L_H, L);
    PUT(R_over_Kf2, RK);
    PUT(i_per_N_A, i1);
    PUT(i_design_A, idesign);
    PUT(j_wire_design_A_per_m2, jw);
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
