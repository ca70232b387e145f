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
    double z; /* the engine's position, from the field's centre (device.h) */
    vc_status st = vc_device_field_position(&dev->d, x_m, &z, err);
    if (st == VC_OK)
        st = vc_fem_round_solve(&dev->d, z, use_design_current, i_A, &out, err);
    if (st != VC_OK)
        return st;
    /* Kf_N_per_A is the magnets' Bl alone; the plant's Kf(x, i) is the coupled F / i, which
     * carries the reluctance force and the armature reaction (Bl at 0 A, their limit) */
    double kf_i = out.current_A != 0.0 ? out.force_N / out.current_A : out.Kf_N_per_A;
    *p = (vc_device_point){x_m, out.current_A, out.Kf_N_per_A, out.L_incremental_H, out.force_N,
                           out.B_gap_mean_T, kf_i};
    return VC_OK;
}

vc_status vc_device_round_geom_check(const vc_design *d, vc_error *err)
{
    vc_axi_geom g;
    double gap_z, gap_r[2];
    vc_status st = vc_mesh_axi_geom_from_design(d, 0, &g, &gap_z, gap_r, err);
    if (st != VC_OK)
        return st;
    /* as the planar bound (vc_device_mesh_geom): no triangle is larger than the equilateral
     * sqrt(3)/4 h^2 of its region's edge bound h (times fem.size_scale), so each piece's
     * area over that bounds its count from below; with grading every edge in the pieces'
     * bounding box is also at most h_air (its grade source, mesh/geometry_round.c), which
     * bounds the box's air (named fem.h_air) and caps the pieces' h */
    vc_mesh_opts mo;
    vc_device_mesh_opts(d, &mo);
    static const char *const KEY[] = {"fem.h_air", "fem.h_magnet", "fem.h_iron", "fem.h_gap"};
    double n[4] = {0}, sc = mo.size_scale, lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    double ha = g.h_air * sc, a_pieces = 0;
    int graded = g.grading > 0 && ha > 0;
    for (int k = 0; k < g.n_pieces; k++) {
        const vc_axi_piece *p = &g.piece[k];
        int disc = p->shape == VC_AXI_DISC;
        double a = disc ? 0.5 * 3.14159265 * p->rect_m[2] * p->rect_m[2]
                        : (p->rect_m[2] - p->rect_m[0]) * (p->rect_m[3] - p->rect_m[1]);
        double h = p->region.h_max_m * sc;
        int kind = (int)p->region.kind;
        if (kind > 0 && kind < 4 && h > 0) {
            int capped = graded && ha < h; /* then fem.h_air sets it */
            h = capped ? ha : h;
            n[capped ? 0 : kind] += a / (0.4330127 * h * h);
            a_pieces += a;
        }
        double box[4] = {disc ? 0 : p->rect_m[0], disc ? p->rect_m[1] - p->rect_m[2] : p->rect_m[1],
                         disc ? p->rect_m[2] : p->rect_m[2], disc ? p->rect_m[1] + p->rect_m[2] : p->rect_m[3]};
        lo[0] = fmin(lo[0], box[0]);
        lo[1] = fmin(lo[1], box[1]);
        hi[0] = fmax(hi[0], box[2]);
        hi[1] = fmax(hi[1], box[3]);
    }
    if (graded && g.n_pieces > 0)
        n[0] += fmax(0, (hi[0] - lo[0]) * (hi[1] - lo[1]) - a_pieces) / (0.4330127 * ha * ha);
    int wi = 0;
    for (int k = 1; k < 4; k++)
        if (n[k] > n[wi])
            wi = k;
    /* no mesh reaches that bound: Delaunay refinement to a longest-edge bound leaves
     * triangles of 1/2.4-1/3.1 of the equilateral's area (measured on round_vca and
     * round_msl, size_scale 0.3-1, uniform or graded h: count / bound 2.42-3.10), so twice
     * the bound is still below every measured count; the bound alone let size_scale = 0.05
     * (1.5e6 against 4.6e6 meshed) mesh for a minute to the cap (issue 27) */
    double total = n[0] + n[1] + n[2] + n[3], about = 2 * total;
    if (!(about <= mo.max_triangles))
        return vc_error_set(err, VC_ERR_INPUT, KEY[wi], 0,
                            "the mesh would need at least %.3g triangles by area, about %.3g at the "
                            "mesher's density (it stops at %d): %s is too fine for this geometry "
                            "(or raise fem.size_scale)",
                            total, about, mo.max_triangles, KEY[wi]);
    return VC_OK;
}

static vc_status round_coupled(vc_device *dev, double x_m, double i_A, vc_device_coupled *c,
                               vc_error *err)
{
    vc_fem_round_out out;
    double z;
    vc_status st = vc_device_round_geom_check(&dev->d, err);
    if (st == VC_OK)
        st = vc_device_field_position(&dev->d, x_m, &z, err);
    if (st == VC_OK)
        st = vc_fem_round_solve(&dev->d, z, 0, i_A, &out, err);
    if (st != VC_OK)
        return st;
    *c = (vc_device_coupled){out.force_N, out.force_stress_N, out.L_incremental_H, out.Kf_N_per_A,
                             {out.H_magnet_far_reverse_A_per_m,
                              {out.H_magnet_far_reverse_xy_m[0], out.H_magnet_far_reverse_xy_m[1]},
                              out.H_magnet_reverse_A_per_m},
                             out.Kf_N_per_A};
    return VC_OK;
}

static vc_status round_build(vc_device *dev, vc_error *err)
{
    /* the rest offset read once for the FEM (auto: the profiles' travel centred in the
     * field), not at every solve */
    vc_status st = dev->o.fem ? vc_device_resolve_rest_offset(&dev->d, err) : VC_OK;
    if (st != VC_OK)
        return st;
    const vc_design *d = &dev->d;
    double dep = d->round.coil_depth_m, hei = d->round.coil_height_m;
    vc_actuator_round w;
    st = vc_actuator_round_eval(d, dep, hei, 0, &w, NULL, NULL, err);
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
    double z0;
    if (dev->o.fem_round_out) /* the caller's solve of the same inputs (vc_device_opts) */
        out = *dev->o.fem_round_out;
    else if ((st = vc_device_field_position(d, 0.0, &z0, err)) != VC_OK ||
             (st = vc_fem_round_solve(d, z0, 1, 0.0, &out, err)) != VC_OK)
        return st; /* at rest */
    vc_device_value_set(&m->kf_N_per_A, out.Kf_N_per_A, VC_DEVICE_FEM,
                        "the axisymmetric FEM at rest (vcoil fem's Kf_N_per_A, Bl)");
    if (!dev->o.l_analytic)
        vc_device_value_set(&m->l_H, out.L_incremental_H, VC_DEVICE_FEM,
                            "the axisymmetric FEM's incremental Le, dpsi/di at the design current "
                            "(vcoil fem's L_incremental_H; no end turns in (r, z))");
    return VC_OK;
}

const vc_device_ops vc_device_round_ops = {"round", round_build, round_solve, round_coupled, NULL,
                                            0, {VC_DEVICE_FEM_AXISYMMETRIC, VC_DEVICE_CIRCUIT_DISC}};
