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

/* The disc circuit (docs/round.md, "Gap-field circuit"). The magnet is a Norton source:
 * flux Br A_m in parallel with its permeance mu0 mu_rec A_m / t_m (Furlani, Permanent
 * Magnet and Electromechanical Devices, 2001, 4.3); the iron is ideal; the load is the
 * gap, a cylindrical shell r_p..r_w of height h: P_gap = 2 pi mu0 h / ln(r_w / r_p),
 * in parallel with two leakage paths (Roters, Electromagnetic Devices, 1941, ch. 5):
 * the pole's and magnet's side facing the wall over the magnet's thickness, where the
 * potential falls linearly to the cup's bottom, P_side = (2 pi mu0 / ln(r_w / r_p)) t_m / 2;
 * and semicircular paths between the coplanar tops of pole and wall, per unit length
 * (mu0 / pi) ln(1 + 2 w / g) for faces w wide a gap g apart, P_top = 2 mu0 r_g ln(1 + 2 w / g)
 * round the mean gap radius. The coil, centred on the gap and overhanging it by e on
 * each side, links the gap's flux, the side path's over e (below) and the top paths
 * whose semicircle rises less than e (above). */
vc_status vc_actuator_round_circuit_eval(const vc_design *d, double depth_m, double height_m,
                                         const vc_actuator_round *w, const vc_actuator_round *wd,
                                         const vc_actuator_round *wh,
                                         vc_actuator_round_circuit *c,
                                         vc_actuator_round_circuit *c_depth,
                                         vc_actuator_round_circuit *c_height, vc_error *err)
{
    memset(c, 0, sizeof *c);
    const double rp = d->round.pole_radius_m, rw = d->round.cup_radius_m - d->round.cup_wall_m;
    const double h = d->round.pole_thickness_m, tm = d->round.magnet_thickness_m;
    const double rm = d->round.magnet_radius_m, wall = d->round.cup_wall_m;
    if (d->round.magnet != VC_ROUND_DISC || d->round.plate_thickness_m > 0.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round circuit: a disc magnet without a top plate only "
                            "(round.magnet = disc, round.plate_thickness = 0)");
    if (!(rw > rp && rp > 0 && h > 0 && tm > 0 && rm > 0 && height_m > 0 && depth_m > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round circuit: the gap %g..%g mm, pole %g mm, magnet %g mm",
                            rp * 1e3, rw * 1e3, h * 1e3, tm * 1e3);
    const double lnr = log(rw / rp), g = rw - rp, rg = 0.5 * (rp + rw);
    const double Am = VC_PI * rm * rm;
    const double shell = 2.0 * VC_PI * VC_MU0 / lnr; /* permeance per height of the shell */
    c->P_magnet_H = VC_MU0 * d->magnet.mu_rec * Am / tm;
    c->P_gap_H = shell * h;
    c->P_side_H = shell * 0.5 * tm;
    c->P_top_H = 2.0 * VC_MU0 * rg * log(1.0 + 2.0 * wall / g);
    double Ptot = c->P_magnet_H + c->P_gap_H + c->P_side_H + c->P_top_H;
    c->mmf_A = vc_design_magnet_br(d) * Am / Ptot;
    c->Phi_gap_Wb = c->P_gap_H * c->mmf_A;
    c->leakage_factor = (c->P_gap_H + c->P_side_H + c->P_top_H) / c->P_gap_H;
    /* the linked permeance and its derivative in the height (e = (H - h) / 2) */
    double e = 0.5 * (height_m - h), P = 0.0, dP_dH = 0.0;
    if (e <= 0.0) { /* underhung: the coil links the fraction H / h of the gap's flux */
        P = c->P_gap_H * height_m / h;
        dP_dH = c->P_gap_H / h;
    } else {
        double es = fmin(e, tm);
        P = c->P_gap_H + shell * (es - es * es / (2.0 * tm));
        dP_dH = e < tm ? 0.5 * shell * (1.0 - e / tm) : 0.0;
        double lo = 0.5 * g, hi = 0.5 * g + wall;
        if (e > lo) {
            double et = fmin(e, hi);
            P += 2.0 * VC_MU0 * rg * log(et / lo);
            if (e < hi)
                dP_dH += 0.5 * 2.0 * VC_MU0 * rg / e;
        }
    }
    c->Phi_link_Wb = c->mmf_A * P;
    c->B_gap_T = c->Phi_gap_Wb / (2.0 * VC_PI * w->r_mean_m * h);
    c->Bl_N_per_A = w->N * c->Phi_link_Wb / height_m;
    for (int k = 0; k < 2; k++) {
        vc_actuator_round_circuit *q = k ? c_height : c_depth;
        const vc_actuator_round *dw = k ? wh : wd;
        if (!q)
            continue;
        memset(q, 0, sizeof *q);
        double dPhi = k ? c->mmf_A * dP_dH : 0.0;
        q->Phi_link_Wb = dPhi;
        q->B_gap_T = -c->B_gap_T / w->r_mean_m * (dw ? dw->r_mean_m : 0.0);
        double dN = dw ? dw->N : 0.0;
        q->Bl_N_per_A = dN * c->Phi_link_Wb / height_m + w->N * dPhi / height_m -
                        (k ? w->N * c->Phi_link_Wb / (height_m * height_m) : 0.0);
    }
    return VC_OK;
}
