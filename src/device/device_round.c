/* device_round.c - the round kind (docs/round.md): the winding (actuator_round.c) for
 * N, R and the mass, the disc circuit's Bl for comparison, and the axisymmetric FEM
 * (fem_axi_actuator.c, whose mapping from the design is mesh/geometry_round.c) for Bl
 * and Le. */
#include <math.h>
#include <string.h>

#include "device/device_int.h"

static vc_status round_solve(vc_device *dev, double x_m, int use_design_current, double i_A,
                             vc_device_point *p, vc_error *err)
{
    vc_fem_round_out out;
    vc_status st = vc_fem_round_solve(&dev->d, x_m, use_design_current, i_A, &out, err);
    if (st != VC_OK)
        return st;
    *p = (vc_device_point){x_m, out.current_A, out.Kf_N_per_A, out.L_incremental_H, out.force_N,
                           out.B_gap_mean_T};
    return VC_OK;
}

static vc_status round_magnets(vc_device *dev, double i_A, vc_device_magnets *m, vc_error *err)
{
    vc_fem_round_out out;
    vc_status st = vc_fem_round_solve(&dev->d, 0.0, 0, i_A, &out, err);
    if (st != VC_OK)
        return st;
    *m = (vc_device_magnets){out.H_magnet_far_reverse_A_per_m,
                             {out.H_magnet_far_reverse_xy_m[0], out.H_magnet_far_reverse_xy_m[1]},
                             out.H_magnet_reverse_A_per_m};
    return VC_OK;
}

static vc_status round_build(vc_device *dev, vc_error *err)
{
    const vc_design *d = &dev->d;
    double dep = d->round.coil_depth_m, hei = d->round.coil_height_m;
    vc_actuator_round w;
    vc_status st = vc_actuator_round_eval(d, dep, hei, 0, &w, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    vc_device_plant *m = &dev->model;
    vc_device_value_set(&m->r_ohm, w.R_ohm, VC_DEVICE_ANALYTIC,
                        "the winding: rho(T) N 2 pi r_mean / A_wire at coil.temperature");
    vc_device_value_set(&m->mass_kg, w.mass_kg, VC_DEVICE_ANALYTIC, "copper + coil.former_mass");
    m->t_ref_K = d->coil.temperature_K;
    m->alpha_per_K = d->wire.temp_coeff_per_K;
    m->turns = w.N;
    m->bundle_area_m2 = w.A_bundle_m2;
    dev->i_design_A = d->coil.j_design_A_per_m2 * w.A_bundle_m2 / w.N;
    m->i_design_A = dev->i_design_A;
    /* the disc circuit's Bl where it covers the design (no ring magnet, no top plate) */
    vc_actuator_round_circuit c;
    vc_error e;
    vc_error_clear(&e);
    if (vc_actuator_round_circuit_eval(d, dep, hei, &w, NULL, NULL, &c, NULL, NULL, &e) == VC_OK)
        dev->kf_analytic = c.Bl_N_per_A;
    vc_device_value_set(&m->kf_N_per_A, dev->kf_analytic, VC_DEVICE_ANALYTIC,
                        "the disc circuit's Bl (no FEM ran)%s",
                        isfinite(dev->kf_analytic) ? "" : ": not for this magnet");
    /* the round kind has no analytic inductance */
    vc_device_value_set(&m->l_H, NAN, VC_DEVICE_ANALYTIC,
                        "none: the round kind has no analytic L (no FEM ran; give plant.l)");
    if (!dev->o.fem)
        return VC_OK;
    vc_fem_round_out out;
    if (dev->o.fem_round_out) /* the caller's solve of the same inputs (vc_device_opts) */
        out = *dev->o.fem_round_out;
    else if ((st = vc_fem_round_solve(d, 0.0, 1, 0.0, &out, err)) != VC_OK)
        return st;
    vc_device_value_set(&m->kf_N_per_A, out.Kf_N_per_A, VC_DEVICE_FEM,
                        "the axisymmetric FEM at rest (vcoil fem's Kf_N_per_A, Bl)");
    if (!dev->o.l_analytic)
        vc_device_value_set(&m->l_H, out.L_incremental_H, VC_DEVICE_FEM,
                            "the axisymmetric FEM's incremental Le, dpsi/di at the design current "
                            "(vcoil fem's L_incremental_H; no end turns in (r, z))");
    return VC_OK;
}

const vc_device_ops vc_device_round_ops = {"round", round_build, round_solve, round_magnets, NULL};
