/* fem_axi_actuator.c - a round actuator's field, Bl, L and force from its design.
 *
 * Three solves on one mesh (docs/round.md, "FEM"): the magnets alone (B in the
 * gap, the iron's loading, Bl as the Lorentz force of 1 A on that field and the
 * magnets' linkage); the coil alone with the permeability frozen at the
 * magnets' operating point (the secant L, from the energy 2 W / I^2 and from
 * the linkage); and the coupled problem at the requested current (the force by
 * Lorentz and by the weighted Maxwell stress, which includes the reluctance
 * force the iron exerts), with the incremental inductance dpsi/di there (the
 * Le a loudspeaker engineer means: the Newton Jacobian's step for 1 A more). The
 * solver is the axisymmetric engine of fem_axi.c; signs follow its convention
 * (a region's current along +z is along -phi, so F_z = int J B_r dV). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fem/fem_int.h"

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double vc_fem_round_turns(const vc_design *d)
{
    if (d->coil.turns > 0)
        return (double)d->coil.turns;
    double aw = 0.25 * VC_PI * d->coil.wire_diameter_m * d->coil.wire_diameter_m;
    double n = floor(d->coil.fill_factor * d->round.coil_depth_m * d->round.coil_height_m / aw);
    return n >= 1.0 ? n : 1.0;
}

/* Materials: iron on the curve, magnets along their direction, coil current density J
 * (fem_int.h; the field map in fem_axi_map.c uses it too). */
vc_status vc_fem_round_materials(vc_fem *f, const vc_design *d, const vc_fem_bh *bh, double br,
                                 double J, vc_error *err)
{
    const vc_mesh *m = vc_fem_mesh(f);
    vc_status st = VC_OK;
    for (int r = 0; r < m->n_regions && st == VC_OK; r++) {
        vc_fem_region_props p;
        memset(&p, 0, sizeof p);
        p.material = VC_FEM_MAT_LINEAR;
        p.mu_r = 1.0;
        switch (m->region[r].kind) {
        case VC_REGION_IRON:
            if (d->iron.mu_r > 0.0) {
                p.mu_r = d->iron.mu_r; /* linear iron (iron.mu_r) */
            } else {
                p.material = VC_FEM_MAT_BH;
                p.bh = bh;
            }
            break;
        case VC_REGION_MAGNET:
            p.material = VC_FEM_MAT_MAGNET;
            p.mu_r = d->magnet.mu_rec;
            p.Br_T[0] = br * m->region[r].mag_dir[0];
            p.Br_T[1] = br * m->region[r].mag_dir[1];
            break;
        case VC_REGION_COIL:
            p.J_A_per_m2 = J * m->region[r].current_sign;
            break;
        default:
            break;
        }
        st = vc_fem_set_region(f, r, &p, err);
    }
    return st;
}

/* A stroke's refactor criterion (as the planar sweep's, fem_stroke.c sweep_geom): from
 * a nearby position's field, a CG that needs more than 2 iterations, or misses its
 * forcing term in 15, has the next step factorise afresh. */
enum { SWEEP_CG_REFRESH = 2, SWEEP_MAX_CG = 15 };

static vc_status solve(vc_fem *f, const vc_design *d, int warm, int sweep, vc_fem_round_out *out,
                       vc_error *err)
{
    vc_fem_solve_opts o;
    vc_fem_solve_opts_default(&o);
    o.rtol = d->fem.newton_tol;
    o.max_newton = d->fem.newton_max_iter;
    o.warm_start = warm;
    if (sweep) {
        o.cg_refresh = SWEEP_CG_REFRESH;
        o.max_cg = SWEEP_MAX_CG;
    }
    vc_fem_solve_info info;
    vc_status st = vc_fem_solve(f, &o, &info, NULL, NULL, err);
    out->newton_iterations += info.newton_iterations;
    out->residual = fmax(out->residual, info.end == VC_FEM_END_ZERO ? 0.0 : info.residual);
    return st;
}

/* Meshes the cross-section of g at the design's quality and size settings. */
static vc_status mesh_geom(const vc_design *d, const vc_axi_geom *g, vc_mesh **m, vc_error *err)
{
    vc_pslg *p = NULL;
    vc_status st = vc_geom_axi_build(g, &p, err);
    if (st != VC_OK)
        return st;
    vc_mesh_opts mo;
    vc_mesh_opts_default(&mo);
    mo.min_angle_bound_deg = d->fem.min_angle_rad * 180 / M_PI;
    mo.size_scale = d->fem.size_scale;
    st = vc_mesh_generate(p, &mo, m, err);
    vc_pslg_free(&p);
    return st;
}

/* The coil as the force body, and N I1 / S in it (I1 = 1 A): what steps 1-3 share. */
typedef struct {
    const vc_design *d;
    const vc_fem_bh *bh;
    const vc_axi_piece *cp;
    int coil;
    double N, S;
    int *body;
    double *Jr;
    int warm; /* 1: the magnets-alone Newton starts from the engine's potential */
    int sweep; /* 1: a stroke position (vc_fem_round_run_on): the sweep's refactor criterion */
} round_ctx;

/* The incremental inductance dpsi/di at the engine's solution, whose sources are
 * the magnets (remanence br) and the coil's current density J: the coil's unit
 * current alone as the source of the Newton Jacobian's step there (the problem of
 * vc_fem_incremental_solve, solved on the kept factorisation); the solution and its
 * sources are restored. */
static vc_status incremental(vc_fem *f, const round_ctx *c, double br, double J, double *L_H,
                             vc_error *err)
{
    const vc_mesh *m = vc_fem_mesh(f);
    size_t bytes = (size_t)m->n_nodes * sizeof(double);
    double *A0 = malloc(bytes), *dA = malloc(bytes);
    vc_status st = VC_OK;
    if (!A0 || !dA)
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (round fem)");
    if (st == VC_OK) {
        memcpy(A0, vc_fem_potential(f), bytes);
        st = vc_fem_round_materials(f, c->d, c->bh, 0.0, c->N / c->S, err);
    }
    /* the Newton Jacobian's step by CG on the converged Newton's factorisation (a
     * linkage: its error is the square of the solve's, fem_actuator.c linkage_rtol) */
    if (st == VC_OK &&
        (st = vc_fem_jacobian_solve(f, A0, dA, 0, 0.1 * sqrt(c->d->fem.newton_tol), 40, err)) ==
            VC_OK &&
        (st = vc_fem_set_potential(f, dA, err)) == VC_OK)
        *L_H = c->N / c->S * vc_fem_region_integral_A(f, c->coil);
    if (st == VC_OK && (st = vc_fem_round_materials(f, c->d, c->bh, br, J, err)) == VC_OK)
        st = vc_fem_set_potential(f, A0, err);
    free(A0);
    free(dA);
    return st;
}

/* The magnets' worst reverse fields in the engine's solution, kept when worse
 * (the first call, on the magnets alone, starts them). */
static vc_status reverse_field(const vc_fem *f, const vc_design *d, int first,
                               vc_fem_round_out *out, vc_error *err)
{
    vc_fem_magnet_field mf;
    vc_status st = vc_fem_magnet_reverse_H(f, d->fem.corner_distance_m, &mf, err);
    if (st != VC_OK)
        return st;
    if (first || mf.H_reverse_A_per_m > out->H_magnet_reverse_A_per_m) {
        out->H_magnet_reverse_A_per_m = mf.H_reverse_A_per_m;
        memcpy(out->H_magnet_reverse_xy_m, mf.xy_m, sizeof mf.xy_m);
    }
    if (first || mf.H_far_reverse_A_per_m > out->H_magnet_far_reverse_A_per_m) {
        out->H_magnet_far_reverse_A_per_m = mf.H_far_reverse_A_per_m;
        memcpy(out->H_magnet_far_reverse_xy_m, mf.far_xy_m, sizeof mf.far_xy_m);
    }
    return VC_OK;
}

/* 1. magnets alone: the gap field, the iron's peak, Bl from the Lorentz force of 1 A
 * on that field, the magnets' linkage with the coil and the incremental L there. */
static vc_status magnets_alone(vc_fem *f, const round_ctx *c, vc_fem_round_out *out,
                               vc_error *err)
{
    const vc_mesh *m = vc_fem_mesh(f);
    const vc_axi_piece *cp = c->cp;
    vc_status st;
    if ((st = vc_fem_round_materials(f, c->d, c->bh, vc_design_magnet_br(c->d), 0.0, err)) != VC_OK ||
        (st = solve(f, c->d, c->warm, c->sweep, out, err)) != VC_OK)
        return st;
    double B[2], F[2];
    vc_fem_region_mean_B(f, c->coil, B, NULL);
    out->B_gap_mean_T = B[0];
    if (c->sweep) /* a stroke prints none of the point figures below (NaN) */
        out->B_gap_center_T = out->B_iron_max_T = NAN;
    if (!c->sweep && (st = vc_fem_B_at(f, 0.5 * (cp->rect_m[0] + cp->rect_m[2]),
                          0.5 * (cp->rect_m[1] + cp->rect_m[3]), B, err)) != VC_OK)
        return st;
    if (!c->sweep)
        out->B_gap_center_T = B[0];
    for (int r = 0; r < m->n_regions && !c->sweep; r++) {
        if (m->region[r].kind != VC_REGION_IRON)
            continue;
        double b, xy[2];
        vc_error e2;
        vc_error_clear(&e2);
        if (vc_fem_region_peak_B(f, r, c->d->fem.corner_distance_m, &b, xy, &e2) == VC_OK)
            out->B_iron_max_T = fmax(out->B_iron_max_T, b);
    }
    vc_fem_force_lorentz(f, c->body, c->Jr, F);
    out->Kf_N_per_A = F[1];
    out->psi_magnet_Wb = c->N / c->S * vc_fem_region_integral_A(f, c->coil);
    if (c->sweep)
        out->H_magnet_reverse_A_per_m = out->H_magnet_far_reverse_A_per_m = NAN;
    if (!c->sweep && (st = reverse_field(f, c->d, 1, out, err)) != VC_OK)
        return st;
    return incremental(f, c, vc_design_magnet_br(c->d), 0.0, &out->L_incremental_0_H, err);
}

static vc_status coil_frozen_then_coupled(vc_fem *f, const round_ctx *c, const double *A_mag,
                                          vc_fem_round_out *out, vc_error *err);

/* 2. coil alone, frozen permeability: the secant L at the magnets' point;
 * 3. coupled at the current: the incremental L there, the force by Lorentz and
 * by the Maxwell stress. */
static vc_status coil_and_coupled(vc_fem *f, const round_ctx *c, vc_fem_round_out *out,
                                  vc_error *err)
{
    vc_status st;
    /* the magnets' field, to start the coupled Newton from (issue 25: 3 to 4 steps
     * instead of 8 from A = 0; the coil's field at the design current is small beside it) */
    size_t nn = (size_t)vc_fem_mesh(f)->n_nodes;
    double *A_mag = malloc(nn * sizeof *A_mag);
    if (!A_mag)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (round fem)");
    memcpy(A_mag, vc_fem_potential(f), nn * sizeof *A_mag);
    st = coil_frozen_then_coupled(f, c, A_mag, out, err);
    free(A_mag);
    return st;
}

static vc_status coil_frozen_then_coupled(vc_fem *f, const round_ctx *c, const double *A_mag,
                                          vc_fem_round_out *out, vc_error *err)
{
    const vc_design *d = c->d;
    const double I1 = 1.0;
    vc_status st;
    /* a linear problem: one solve of the secant matrix, by CG on the magnets' Newton
     * factorisation when that converges (kept for the coupled Newton after it) */
    double *Ac = malloc((size_t)vc_fem_mesh(f)->n_nodes * sizeof *Ac);
    if (!Ac)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (round fem)");
    if ((st = vc_fem_set_frozen(f, 1, err)) == VC_OK &&
        (st = vc_fem_round_materials(f, d, c->bh, 0.0, c->N * I1 / c->S, err)) == VC_OK &&
        (st = vc_fem_jacobian_solve(f, A_mag, Ac, 0, 0.1 * sqrt(d->fem.newton_tol), 40, err)) ==
            VC_OK)
        st = vc_fem_set_potential(f, Ac, err);
    free(Ac);
    if (st != VC_OK)
        return st;
    out->L_H = 2.0 * vc_fem_energy(f) / (I1 * I1);
    out->L_flux_H = c->N / c->S * vc_fem_region_integral_A(f, c->coil) / I1;
    if ((st = vc_fem_set_frozen(f, 0, err)) != VC_OK ||
        (st = vc_fem_round_materials(f, d, c->bh, vc_design_magnet_br(d), c->N * out->current_A / c->S, err)) !=
            VC_OK ||
        (st = vc_fem_set_potential(f, A_mag, err)) != VC_OK ||
        (st = solve(f, d, 1, c->sweep, out, err)) != VC_OK)
        return st;
    out->psi_Wb = c->N / c->S * vc_fem_region_integral_A(f, c->coil);
    if (!c->sweep && (st = reverse_field(f, d, 0, out, err)) != VC_OK)
        return st;
    if (out->current_A == 0.0) {
        out->L_incremental_H = out->L_incremental_0_H; /* the same operating point */
        return VC_OK;
    }
    if ((st = incremental(f, c, vc_design_magnet_br(d), c->N * out->current_A / c->S,
                          &out->L_incremental_H, err)) != VC_OK)
        return st;
    double F[2];
    vc_fem_force_lorentz(f, c->body, NULL, F);
    out->force_N = F[1];
    /* the shell stays in the air around the coil: within the clearances */
    const vc_axi_piece *cp = c->cp;
    double shell = 0.8 * fmin(d->coil.clearance_m, 0.5 * (cp->rect_m[3] - cp->rect_m[1]));
    if ((st = vc_fem_force_stress(f, c->body, shell, NULL, F, err)) != VC_OK)
        return st;
    out->force_stress_N = F[1];
    return VC_OK;
}

vc_status vc_fem_round_solve(const vc_design *d, double position_m, int use_design_current,
                             double current_A, vc_fem_round_out *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_axi_geom g;
    double gap_z, gap_r[2];
    vc_status st = vc_mesh_axi_geom_from_design(d, position_m, &g, &gap_z, gap_r, err);
    if (st != VC_OK)
        return st;
    double t0 = wall_s();
    vc_mesh *m = NULL;
    vc_fem *f = NULL;
    vc_fem_bh *bh = NULL;
    if ((st = mesh_geom(d, &g, &m, err)) != VC_OK)
        return st;
    out->mesh_s = wall_s() - t0;
    t0 = wall_s();
    round_ctx c = {.d = d, .cp = &g.piece[VC_AXI_COIL], .coil = 1 + VC_AXI_COIL};
    if ((st = vc_fem_round_bh_read(d, &bh, err)) != VC_OK || (st = vc_fem_new(m, &f, err)) != VC_OK)
        goto done;
    c.bh = bh;
    /* fem.outer = open: the half-circle's exact exterior (fem_axi_open.c) */
    if (g.far_circle && (st = vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, err)) != VC_OK)
        goto done;
    out->nodes = m->n_nodes;
    out->triangles = m->n_tri;
    c.S = (c.cp->rect_m[2] - c.cp->rect_m[0]) * (c.cp->rect_m[3] - c.cp->rect_m[1]);
    c.N = vc_fem_round_turns(d);
    out->turns = c.N;
    out->current_A = use_design_current ? d->coil.j_design_A_per_m2 * c.S / c.N : current_A;
    c.body = calloc((size_t)m->n_regions, sizeof *c.body);
    c.Jr = calloc((size_t)m->n_regions, sizeof *c.Jr);
    if (!c.body || !c.Jr) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (round fem)");
        goto done;
    }
    c.body[c.coil] = 1;
    c.Jr[c.coil] = c.N / c.S; /* N I1 / S with I1 = 1 A */
    if ((st = magnets_alone(f, &c, out, err)) == VC_OK)
        st = coil_and_coupled(f, &c, out, err);
done:
    free(c.body);
    free(c.Jr);
    out->solve_s = wall_s() - t0;
    vc_fem_free(&f);
    vc_fem_bh_free(&bh);
    vc_mesh_free(&m);
    return st;
}

/* ---- a stroke sweep's position on a slid mesh (fem_axi_stroke.c, docs/fem.md "Stroke
 * sweeps") */

vc_status vc_fem_round_bh_read(const vc_design *d, vc_fem_bh **bh, vc_error *err)
{
    *bh = NULL;
    if (d->iron.mu_r > 0.0)
        return VC_OK; /* linear iron (iron.mu_r): no curve */
    char path[VC_PATH_MAX + 64];
    if (d->files.iron[0])
        snprintf(path, sizeof path, "%s", d->files.iron);
    else if (strchr(d->iron.material, '/'))
        snprintf(path, sizeof path, "%s", d->iron.material);
    else
        snprintf(path, sizeof path, "data/materials/%s.csv", d->iron.material);
    return vc_fem_bh_read(path, bh, err);
}

vc_status vc_fem_round_run_on(vc_fem *f, const vc_design *d, const vc_fem_bh *bh,
                              const vc_axi_piece *coil, int use_design_current, double current_A,
                              double *A_mag, int warm, vc_fem_round_out *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    const vc_mesh *m = vc_fem_mesh(f);
    double t0 = wall_s();
    round_ctx c = {.d = d, .bh = bh, .cp = coil, .coil = 1 + VC_AXI_COIL,
                   .warm = A_mag && warm, .sweep = 1};
    out->nodes = m->n_nodes;
    out->triangles = m->n_tri;
    c.S = (coil->rect_m[2] - coil->rect_m[0]) * (coil->rect_m[3] - coil->rect_m[1]);
    c.N = vc_fem_round_turns(d);
    out->turns = c.N;
    out->current_A = use_design_current ? d->coil.j_design_A_per_m2 * c.S / c.N : current_A;
    c.body = calloc((size_t)m->n_regions, sizeof *c.body);
    c.Jr = calloc((size_t)m->n_regions, sizeof *c.Jr);
    vc_status st = VC_OK;
    if (!c.body || !c.Jr)
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (round fem)");
    if (st == VC_OK) {
        c.body[c.coil] = 1;
        c.Jr[c.coil] = c.N / c.S; /* N I1 / S with I1 = 1 A */
    }
    if (st == VC_OK && c.warm)
        st = vc_fem_set_potential(f, A_mag, err);
    if (st == VC_OK && (st = magnets_alone(f, &c, out, err)) == VC_OK) {
        if (A_mag)
            memcpy(A_mag, vc_fem_potential(f), (size_t)m->n_nodes * sizeof *A_mag);
        st = coil_and_coupled(f, &c, out, err);
    }
    free(c.body);
    free(c.Jr);
    out->solve_s = wall_s() - t0;
    return st;
}
