/* actuator_round.c - the round coil's winding (docs/round.md, "Presizing"): turns,
 * mean turn, wire length, resistance and moving mass of a cylindrical coil of
 * rectangular section, with exact derivatives with respect to its depth and
 * height. Resistance: R = rho(T) l / A with rho(T) = rho20 (1 + alpha (T - T20))
 * (the linear copper law the flat model uses, paper 2.5). The turns of a given
 * fill: N = fill depth height / A_wire. Mean turn 2 pi (r_inner + depth / 2). */
#include <math.h>
#include <string.h>

#include "actuator/actuator.h"
#include "core/consts.h"

vc_status vc_actuator_round_eval(const vc_design *d, double depth_m, double height_m,
                                 int continuous, vc_actuator_round *a,
                                 vc_actuator_round *d_depth, vc_actuator_round *d_height,
                                 vc_error *err)
{
    memset(a, 0, sizeof *a);
    const double dw = d->coil.wire_diameter_m;
    if (!(depth_m > 0 && height_m > 0 && dw > 0 && isfinite(depth_m + height_m)))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round coil: depth %g m, height %g m, wire %g m (need > 0)", depth_m,
                            height_m, dw);
    a->A_wire_m2 = 0.25 * VC_PI * dw * dw;
    a->A_bundle_m2 = depth_m * height_m;
    /* dN/d(depth), dN/d(height): 0 for fixed turns */
    double dN_dd = 0.0, dN_dh = 0.0;
    if (d->coil.turns > 0) {
        a->N = (double)d->coil.turns;
    } else {
        double n = d->coil.fill_factor * a->A_bundle_m2 / a->A_wire_m2;
        a->N = continuous ? n : floor(n);
        dN_dd = d->coil.fill_factor * height_m / a->A_wire_m2;
        dN_dh = d->coil.fill_factor * depth_m / a->A_wire_m2;
    }
    if (!(a->N >= 1.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round coil: %.3g turns fit %g x %g mm at fill %g", a->N,
                            depth_m * 1e3, height_m * 1e3, d->coil.fill_factor);
    a->r_inner_m = d->round.coil_inner_radius_m > 0.0
                       ? d->round.coil_inner_radius_m
                       : d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m;
    a->r_mean_m = a->r_inner_m + 0.5 * depth_m;
    a->l_turn_m = 2.0 * VC_PI * a->r_mean_m;
    a->wire_length_m = a->N * a->l_turn_m;
    double rho = d->wire.resistivity_ohm_m *
                 (1.0 + d->wire.temp_coeff_per_K * (d->coil.temperature_K - VC_T20_K));
    a->R_ohm = rho * a->wire_length_m / a->A_wire_m2;
    a->mass_cu_kg = d->wire.density_kg_per_m3 * a->A_wire_m2 * a->wire_length_m;
    a->mass_kg = a->mass_cu_kg + d->coil.former_mass_kg;
    /* the chain rule through N and l_turn (dl_turn/d depth = pi, /d height = 0) */
    for (int k = 0; k < 2; k++) {
        vc_actuator_round *g = k ? d_height : d_depth;
        if (!g)
            continue;
        memset(g, 0, sizeof *g);
        double dN = k ? dN_dh : dN_dd, dl = k ? 0.0 : VC_PI;
        g->N = dN;
        g->A_bundle_m2 = k ? depth_m : height_m;
        g->r_mean_m = k ? 0.0 : 0.5;
        g->l_turn_m = dl;
        g->wire_length_m = dN * a->l_turn_m + a->N * dl;
        g->R_ohm = rho * g->wire_length_m / a->A_wire_m2;
        g->mass_cu_kg = d->wire.density_kg_per_m3 * a->A_wire_m2 * g->wire_length_m;
        g->mass_kg = g->mass_cu_kg;
    }
    return VC_OK;
}
