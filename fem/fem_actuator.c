/* fem_actuator.c - the voice-coil actuator through FEM: mesh, solve, the `fem`
 * figures (docs/fem.md).
 *
 * Models (docs/fem.md "One solve"): the quarter model solves the magnets' field
 * with Neumann on both cuts, then the coil's own field with the permeability
 * frozen at that operating point and A = 0 on y = 0 (the coil current is odd in
 * y); the half and full models solve magnets and coil together. Results are
 * for the full device: integrals of quantities even under the mirrors are
 * multiplied by `mirror` (4, 2, 1). Regions are found through the mesh's
 * layout (vc_mesh_layout), never by name.
 *
 * Force: Lorentz F = N I l (<Bx>_upper - <Bx>_lower) generalised to
 * F = l int J Bx dS (Jackson eq. 5.12), cross-checked by the weighted Maxwell
 * stress (fem_post.c) on the coil bundles. Inductance: flux linkage of the
 * frozen-permeability coil field, psi = (l / I) int J A dS, L = psi / I
 * (Hammond, "Electromagnetism for Engineers", ch. 6; active length only), and
 * from its energy, L = 2 W / I^2; the incremental dpsi/di from the exact
 * Jacobian at the operating point; the end turns in closed form (fem_endturn.c).
 *
 * A run is a list of steps (run() at the end): setup, main_field, gap_figures,
 * iron_figures, main_forces, coil_field, incremental, magnet_linkage, finish;
 * the steps that change the engine's sources or conditions end with
 * restore_main, so plots and later resolves see the main field. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fem/fem_int.h"

struct vc_fem_actuator {
    vc_mesh_geom geom;
    vc_mesh_layout layout; /* the pieces of geom: region index, rectangle, role per key */
    vc_mesh *mesh;
    vc_fem *fem;         /* the main field (magnets, or magnets + coil) */
    vc_fem_bh *own_bh;   /* read from iron_path */
    double *A_coil;      /* frozen-permeability coil field at I_ref */
    double *A_coil_prev; /* the coil field before A_coil (a stroke's position before) */
    double *A_coil_prev2;/* and the one before that */
    double coil_x[3];    /* the positions of A_coil, A_coil_prev and A_coil_prev2 */
    int have_coil;       /* how many of the three hold fields on this mesh's nodes (the
                            next coil field's start) */
    double end_in[5], end_L_H; /* the end turns' L for these inputs (N, l, window, height,
                                  thickness; the same at every stroke position) */
    int *in_coil;        /* n_regions flags */
    double *J_unit;      /* n_regions: J per ampere */
    int mesh_borrowed;   /* the mesh is the caller's (vc_fem_actuator_on_mesh) */
};

void vc_fem_actuator_in_default(vc_fem_actuator_in *in)
{
    memset(in, 0, sizeof *in);
    vc_mesh_geom_default(&in->geom);
    vc_mesh_opts_default(&in->mesh);
    in->iron_path = "data/materials/1010.csv";
    in->Br_T = 1.3;
    in->mu_rec = 1.05;
    in->turns = 218;
    in->current_A = 0.0;
    in->length_m = 0.1;
    in->open_boundary = 1;
    in->corner_exclude_m = 1e-3;
    in->nested = 1;
    vc_fem_solve_opts_default(&in->solve);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void say(vc_log_fn log, void *user, const char *msg)
{
    if (log)
        log(0, msg, user);
}

/* Materials and sources: magnets with Br (or none), coil current I (J = sign N I / S
 * over the full bundle's area S). */
static vc_status set_props(vc_fem_actuator *a, const vc_fem_actuator_in *in, const vc_fem_bh *bh,
                           int magnets, double I, vc_error *err)
{
    const vc_mesh *m = a->mesh;
    double S = a->geom.coil_thickness * a->geom.coil_height;
    for (int r = 0; r < m->n_regions; r++) {
        const vc_region *rg = &m->region[r];
        vc_fem_region_props p;
        memset(&p, 0, sizeof p);
        p.material = VC_FEM_MAT_LINEAR;
        p.mu_r = 1.0;
        a->in_coil[r] = 0;
        a->J_unit[r] = 0.0;
        switch (rg->kind) {
        case VC_REGION_MAGNET:
            p.material = VC_FEM_MAT_MAGNET;
            p.mu_r = in->mu_rec;
            if (magnets) {
                p.Br_T[0] = in->Br_T * rg->mag_dir[0];
                p.Br_T[1] = in->Br_T * rg->mag_dir[1];
            }
            break;
        case VC_REGION_IRON:
            if (in->iron_mu_r > 0.0) {
                p.mu_r = in->iron_mu_r; /* linear iron (iron.mu_r) */
            } else {
                p.material = VC_FEM_MAT_BH;
                p.bh = bh;
            }
            break;
        case VC_REGION_COIL:
            a->in_coil[r] = 1;
            a->J_unit[r] = (double)rg->current_sign * in->turns / S;
            p.J_A_per_m2 = a->J_unit[r] * I;
            break;
        default:
            break;
        }
        vc_status st = vc_fem_set_region(a->fem, r, &p, err);
        if (st != VC_OK)
            return st;
    }
    return VC_OK;
}

/* One run's fixed inputs and the model's factors, shared by the steps below. */
typedef struct {
    vc_fem_actuator *a;
    const vc_fem_actuator_in *in;
    const vc_fem_bh *bh;
    int quarter, mirror, coupled, nk;
    double I, I_ref, l, N;
    vc_fem_bc far;
    vc_log_fn log;
    void *user;
} run_ctx;

/* N-turn flux linkage of the engine's current solution with the coil,
 * N/S l sum sign int A over the bundles, full device. */
static double coil_linkage(const run_ctx *c)
{
    const vc_fem_actuator *a = c->a;
    double psi = 0.0;
    for (int r = 0; r < a->mesh->n_regions; r++)
        if (a->in_coil[r])
            psi += c->mirror * c->l * a->J_unit[r] * vc_fem_region_integral_A(a->fem, r);
    return psi;
}

/* Per-key figures of a row on the main field. The row is mirror-symmetric
 * about x = 0 with the one-key parity (every upper magnet along +x, every
 * upper bundle's current +z: Bx even, By odd in x), so a key missing from a
 * half or quarter model equals its mirror key N-1-k. Kf_k = l int J_k Bx dS
 * over key k's bundles (Jackson eq. 5.12), scaled by the bundles' full area
 * over the area present: 1 for a key clear of x = 0 with both bundles, 2 for
 * a key cut by x = 0 or without its lower bundle (Bx odd and J odd in y, the
 * product even), 4 for both. Also sets the single-key gap fields to the middle
 * key's (key nk / 2). */
static vc_status row_keys(vc_fem_actuator *a, const vc_fem_actuator_in *in,
                          vc_fem_actuator_out *out, vc_error *err)
{
    const vc_mesh *m = a->mesh;
    const vc_mesh_geom *g = &a->geom;
    const vc_mesh_layout *lay = &a->layout;
    const int nk = lay->n_keys;
    double S_full = 2.0 * g->coil_thickness * g->coil_height;
    double *J = calloc((size_t)m->n_regions, sizeof *J);
    int *in_k = calloc((size_t)m->n_regions, sizeof *in_k);
    vc_status st = VC_OK;
    if (!J || !in_k) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int k = 0; k < nk && st == VC_OK; k++) {
        int km = lay->key_x_m[k] < 0.0 && g->symmetry != VC_SYM_FULL ? nk - 1 - k : k;
        int ru = vc_mesh_layout_region(lay, VC_ROLE_COIL_UPPER, km);
        int rl = vc_mesh_layout_region(lay, VC_ROLE_COIL_LOWER, km);
        if (ru < 0) {
            st = vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: the mesh has no upper bundle of "
                              "key %d", km);
            break;
        }
        double Bm[2], Au = 0.0, Al = 0.0, Bc[2], F[2];
        vc_fem_region_mean_B(a->fem, ru, Bm, &Au);
        double x = lay->key_x_m[km];
        if ((st = vc_fem_B_at(a->fem, x != 0.0 ? x : 1e-9, lay->bundle_y_m, Bc, err)) != VC_OK)
            break;
        memset(in_k, 0, (size_t)m->n_regions * sizeof *in_k);
        memset(J, 0, (size_t)m->n_regions * sizeof *J);
        in_k[ru] = 1;
        J[ru] = a->J_unit[ru];
        if (rl >= 0) {
            double Bl[2];
            vc_fem_region_mean_B(a->fem, rl, Bl, &Al);
            in_k[rl] = 1;
            J[rl] = a->J_unit[rl];
        }
        vc_fem_force_lorentz(a->fem, in_k, J, F);
        out->key[k].x_center_m = lay->key_x_m[k];
        out->key[k].B_gap_mean_T = Bm[0];
        out->key[k].B_gap_center_T = Bc[0];
        double fac = nearbyint(S_full / (Au + Al)); /* 1, 2 or 4: the area is exact */
        out->key[k].Kf_N_per_A = in->length_m * F[1] * fac;
    }
    out->B_gap_mean_T = out->key[nk / 2].B_gap_mean_T;
    out->B_gap_center_T = out->key[nk / 2].B_gap_center_T;
done:
    free(J);
    free(in_k);
    return st;
}

static vc_status check_in(const vc_fem_actuator_in *in, vc_error *err)
{
    if (!(in->turns > 0.0) || !(in->length_m > 0.0) || !isfinite(in->current_A))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "fem: turns and active length must be > 0, current finite");
    if (!(in->Br_T >= 0.0 && in->Br_T < 3.0) || !(in->mu_rec >= 1.0 && in->mu_rec < 10.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "fem: Br %g T or mu_rec %g out of range", in->Br_T, in->mu_rec);
    /* the end model along the key takes its end from the cross-section's own at the
     * magnets' top (fem_endeffect.c), so the iron must run past the magnets' ends along
     * the key as far as it runs past their top in the cross-section (docs/fem.md, "Kf
     * along the key") */
    double lm = in->magnet_length_m > 0 ? in->magnet_length_m : in->length_m;
    const vc_mesh_geom *g = &in->geom;
    double over_key = 0.5 * (in->iron_length_m - lm);
    double over_cs = 0.5 * g->iron_height - (0.5 * g->magnet_gap + g->magnet_height);
    if (in->iron_length_m > 0 && fabs(in->iron_length_m - lm) > 1e-9 &&
        fabs(over_key - over_cs) > VC_FEM_END_OVERHANG_TOL_M)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "fem: iron.length %g mm against the magnets' %g mm runs %g mm past "
                            "their ends, the cross-section's iron %g mm past their top: the end "
                            "model along the key needs the same (iron.height %g mm, or "
                            "iron.length %g mm)",
                            in->iron_length_m * 1e3, lm * 1e3, over_key * 1e3, over_cs * 1e3,
                            (g->iron_height + 2 * (over_key - over_cs)) * 1e3,
                            (lm + 2 * over_cs) * 1e3);
    if (in->open_boundary && !in->geom.outer_circle)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "fem: the open boundary needs a circular outer boundary");
    return VC_OK;
}

/* 0. inputs checked, the iron curve read once, the model's factors. */
static vc_status setup(run_ctx *c, vc_fem_actuator *a, const vc_fem_actuator_in *in,
                       vc_fem_actuator_out *out, vc_error *err)
{
    vc_status st = check_in(in, err);
    if (st != VC_OK)
        return st;
    memset(c, 0, sizeof *c);
    c->a = a;
    c->in = in;
    c->bh = in->iron;
    if (!c->bh && !(in->iron_mu_r > 0.0)) {
        if (!a->own_bh) {
            if (!in->iron_path)
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: no iron B-H curve given");
            if ((st = vc_fem_bh_read(in->iron_path, &a->own_bh, err)) != VC_OK)
                return st;
        }
        c->bh = a->own_bh;
    }
    const vc_mesh_geom *g = &a->geom;
    c->quarter = g->symmetry == VC_SYM_QUARTER;
    c->mirror = c->quarter ? 4 : g->symmetry == VC_SYM_HALF ? 2 : 1;
    c->I = in->current_A;
    c->l = in->length_m;
    c->N = in->turns;
    c->coupled = !c->quarter && c->I != 0.0;
    c->I_ref = c->I != 0.0 ? c->I : 1.0;
    c->far = in->open_boundary ? VC_FEM_BC_OPEN : VC_FEM_BC_DIRICHLET;
    c->nk = a->layout.n_keys;
    out->mirror = c->mirror;
    out->nodes = a->mesh->n_nodes;
    out->triangles = a->mesh->n_tri;
    out->n_keys = c->nk;
    return VC_OK;
}

/* 1. the main field: magnets (quarter, or no current), or magnets and coil. */
static vc_status main_field(const run_ctx *c, vc_fem_actuator_out *out, vc_error *err)
{
    vc_fem *f = c->a->fem;
    vc_status st;
    vc_fem_set_frozen(f, 0, NULL);
    if ((st = set_props(c->a, c->in, c->bh, 1, c->coupled ? c->I : 0.0, err)) != VC_OK ||
        (st = vc_fem_set_bc(f, VC_BND_SYM_X, VC_FEM_BC_NEUMANN, err)) != VC_OK ||
        (st = vc_fem_set_bc(f, VC_BND_SYM_Y, VC_FEM_BC_NEUMANN, err)) != VC_OK ||
        (st = vc_fem_set_bc(f, VC_BND_FAR, c->far, err)) != VC_OK)
        return st;
    say(c->log, c->user,
        c->coupled ? "fem: magnets and coil (nonlinear)" : "fem: magnets (nonlinear)");
    vc_fem_solve_info info;
    st = vc_fem_solve(f, &c->in->solve, &info, c->log, c->user, err);
    out->newton_iterations = info.newton_iterations;
    out->residual = info.residual;
    if (st != VC_OK)
        vc_error_prefix(err, "fem, %s field: ", c->coupled ? "coupled" : "magnets'");
    return st;
}

/* 2a. the gap field: the bundle's mean Bx and Bx at its centre (per key in a row). */
static vc_status gap_figures(const run_ctx *c, vc_fem_actuator_out *out, vc_error *err)
{
    const vc_mesh_layout *lay = &c->a->layout;
    if (c->nk > 1)
        return row_keys(c->a, c->in, out, err);
    int upper = vc_mesh_layout_region(lay, VC_ROLE_COIL_UPPER, 0);
    if (upper < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: the mesh has no upper bundle");
    double Bm[2], Bc[2];
    vc_fem_region_mean_B(c->a->fem, upper, Bm, NULL);
    out->B_gap_mean_T = Bm[0];
    if (c->in->skip & VC_FEM_SKIP_CENTER) {
        out->B_gap_center_T = NAN;
        return VC_OK;
    }
    vc_status st = vc_fem_B_at(c->a->fem, 1e-9, lay->bundle_y_m, Bc, err);
    out->B_gap_center_T = Bc[0];
    return st;
}

/* Mean |B| across the right wall at y = 0: the flux it carries over its thickness. */
static vc_status wall_mid(const run_ctx *c, const vc_layout_piece *wall, vc_fem_actuator_out *out,
                          vc_error *err)
{
    enum { NS = 201 };
    double *B = malloc(2 * NS * sizeof *B);
    if (!B)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    double xi0 = wall->rect_m[0], xi1 = wall->rect_m[2], s = 0.0;
    vc_status st = vc_fem_B_line(c->a->fem, xi0 + 1e-9, 1e-9, xi1 - 1e-9, 1e-9, NS, NULL, B, err);
    for (int k = 0; k < NS && st == VC_OK; k++)
        s += (k == 0 || k == NS - 1 ? 0.5 : 1.0) * hypot(B[2 * k], B[2 * k + 1]);
    free(B);
    if (st == VC_OK)
        out->B_wall_mid_T = s / (NS - 1);
    return st;
}

/* 2b. the iron's peaks (all elements, and away from corners) and its wall section. */
static vc_status iron_figures(const run_ctx *c, vc_fem_actuator_out *out, vc_error *err)
{
    const vc_mesh *m = c->a->mesh;
    vc_fem *f = c->a->fem;
    vc_status st;
    if (c->in->skip & VC_FEM_SKIP_IRON) {
        out->B_iron_max_T = out->B_iron_far_max_T = out->B_wall_mid_T = NAN;
        return VC_OK;
    }
    out->B_iron_max_T = out->B_iron_far_max_T = 0.0;
    for (int r = 0; r < m->n_regions; r++) {
        if (m->region[r].kind != VC_REGION_IRON)
            continue;
        double b, xy[2];
        if ((st = vc_fem_region_peak_B(f, r, 0.0, &b, xy, err)) != VC_OK)
            return st;
        if (b > out->B_iron_max_T) {
            out->B_iron_max_T = b;
            out->B_iron_max_xy_m[0] = xy[0];
            out->B_iron_max_xy_m[1] = xy[1];
        }
        /* no element away from the corners: no far peak; out of memory is an error */
        vc_error far_err;
        vc_status fst = vc_fem_region_peak_B(f, r, c->in->corner_exclude_m, &b, xy, &far_err);
        if (fst == VC_ERR_NOMEM)
            return vc_error_set(err, fst, NULL, 0, "%s", far_err.msg);
        if (fst == VC_OK && b > out->B_iron_far_max_T) {
            out->B_iron_far_max_T = b;
            out->B_iron_far_max_xy_m[0] = xy[0];
            out->B_iron_far_max_xy_m[1] = xy[1];
        }
    }
    out->B_wall_mid_T = NAN;
    const vc_layout_piece *wall = vc_mesh_layout_find(&c->a->layout, VC_ROLE_IRON_RIGHT, -1);
    return wall && wall->region >= 0 ? wall_mid(c, wall, out, err) : VC_OK;
}

/* 3. forces on the main field (Lorentz; Maxwell stress when coupled) and its linkage. */
static vc_status main_forces(const run_ctx *c, vc_fem_actuator_out *out, double *psi_main,
                             vc_error *err)
{
    vc_fem_actuator *a = c->a;
    double F[2], Fs[2], shell = 0.5 * a->geom.coil_clearance;
    if (c->coupled) {
        vc_fem_force_lorentz(a->fem, a->in_coil, NULL, F);
        out->Kf_lorentz_N_per_A = c->mirror * c->l * F[1] / c->I;
        out->Kf_stress_N_per_A = NAN;
        if (!(c->in->skip & VC_FEM_SKIP_STRESS)) {
            vc_status st = vc_fem_force_stress(a->fem, a->in_coil, shell, NULL, Fs, err);
            if (st != VC_OK)
                return st;
            out->Kf_stress_N_per_A = c->mirror * c->l * Fs[1] / c->I;
        }
    } else {
        vc_fem_force_lorentz(a->fem, a->in_coil, a->J_unit, F);
        out->Kf_lorentz_N_per_A = c->mirror * c->l * F[1];
    }
    /* the odd part vanishes in the quarter model by symmetry: the magnets' A is even in y */
    *psi_main = c->quarter ? 0.0 : coil_linkage(c);
    return VC_OK;
}

/* Back to the main field for post-processing and plots; the first failure wins. */
static vc_status restore_main(const run_ctx *c, const double *A_main, vc_status st, vc_error *err)
{
    vc_fem *f = c->a->fem;
    vc_error e2;
    vc_fem_set_frozen(f, 0, NULL);
    vc_status s2 = set_props(c->a, c->in, c->bh, 1, c->coupled ? c->I : 0.0, &e2);
    if (s2 == VC_OK)
        s2 = vc_fem_set_bc(f, VC_BND_SYM_Y, VC_FEM_BC_NEUMANN, &e2);
    if (s2 == VC_OK)
        s2 = vc_fem_set_potential(f, A_main, &e2);
    if (st == VC_OK && s2 != VC_OK) {
        st = s2;
        if (err)
            *err = e2;
    }
    return st;
}

/* The coil alone at current I (magnets off), A = 0 on y = 0 in the quarter model
 * (the coil's field is odd in y). */
static vc_status coil_alone(const run_ctx *c, double I, vc_error *err)
{
    vc_status st = set_props(c->a, c->in, c->bh, 0, I, err);
    if (st == VC_OK && c->quarter)
        st = vc_fem_set_bc(c->a->fem, VC_BND_SYM_Y, VC_FEM_BC_DIRICHLET, err);
    return st;
}

/* The relative residual of the linear solves whose fields give only a linkage or an
 * energy (the secant and the incremental L): CG's error e is K-orthogonal to its
 * iterate, so f.x and x.K x are off by e.K e, the square of the error (Saad, Iterative
 * Methods for Sparse Linear Systems, 2nd ed., 2003, sec. 6.11.3). A tenth of the
 * square root of Newton's tolerance, 1e-6 by default, leaves L within 1e-9 (measured:
 * 7e-10 of the secant L on grand_key's stroke against 1e-10). */
static double linkage_rtol(const vc_fem_actuator_in *in)
{
    return 0.1 * sqrt(in->solve.rtol);
}

/* The coil field's start for the position a->geom.position from the last three (a
 * stroke: the nodes move smoothly with the coil, so the field at a node does too): the
 * Lagrange polynomial through them (quadratic with three, linear with two: its error
 * O(h^3) against O(h^2), fewer CG iterations) when the new position is a neighbour
 * (within 1.5 of their step), the last one alone after a jump, else none (0: CG from
 * zero). A_coil holds the start, A_coil_prev and A_coil_prev2 the last two fields on
 * return. */
static int coil_start(vc_fem_actuator *a)
{
    size_t n = (size_t)a->mesh->n_nodes;
    double x = a->geom.position, x1 = a->coil_x[0], x2 = a->coil_x[1], x3 = a->coil_x[2];
    if (a->have_coil >= 2 && fabs(x - x1) > 1.5 * fabs(x1 - x2))
        a->have_coil = 1; /* a jump (a chain turning back): the last field alone */
    if (a->have_coil == 3 && fabs(x1 - x2) > 1.5 * fabs(x2 - x3))
        a->have_coil = 2;
    if (a->have_coil == 0)
        return 0;
    double w1 = 1.0, w2 = 0.0, w3 = 0.0; /* Lagrange weights at x */
    if (a->have_coil == 2) {
        w2 = (x - x1) / (x2 - x1);
        w1 = 1.0 - w2;
    } else if (a->have_coil == 3) {
        w1 = (x - x2) * (x - x3) / ((x1 - x2) * (x1 - x3));
        w2 = (x - x1) * (x - x3) / ((x2 - x1) * (x2 - x3));
        w3 = (x - x1) * (x - x2) / ((x3 - x1) * (x3 - x2));
    }
    double *A1 = a->A_coil, *A2 = a->A_coil_prev, *A3 = a->A_coil_prev2;
    for (size_t i = 0; i < n; i++) /* A3 <- the start, then rotate: A_coil the start */
        A3[i] = w1 * A1[i] + w2 * A2[i] + w3 * A3[i];
    a->A_coil = A3;
    a->A_coil_prev = A1;
    a->A_coil_prev2 = A2;
    a->coil_x[2] = x2;
    a->coil_x[1] = x1;
    return 1;
}

/* 4. the coil's own field with the permeability frozen at the main field, at I_ref:
 * the secant inductance from its linkage and from its energy. */
static vc_status coil_field(const run_ctx *c, vc_fem_actuator_out *out, vc_error *err)
{
    vc_fem *f = c->a->fem;
    vc_status st;
    if (c->in->skip & VC_FEM_SKIP_L) {
        out->L_H = out->L_energy_H = NAN;
        return VC_OK;
    }
    if ((st = vc_fem_set_frozen(f, 1, err)) != VC_OK || (st = coil_alone(c, c->I_ref, err)) != VC_OK)
        return st;
    say(c->log, c->user, "fem: coil field (frozen permeability)");
    /* a linear problem: one solve of the secant matrix, by CG on the main Newton's
     * factorisation when that converges (the next solve keeps it as its preconditioner),
     * from the last positions' coil fields; only the linkage and energy are used when
     * coupled (linkage_rtol), the field itself too otherwise (the stress force, the
     * magnets' reverse field) */
    int warm = coil_start(c->a);
    double rtol = c->coupled ? linkage_rtol(c->in) : c->in->solve.rtol;
    if ((st = vc_fem_jacobian_solve(f, vc_fem_potential(f), c->a->A_coil, warm, rtol,
                                    c->in->solve.max_cg, err)) != VC_OK ||
        (st = vc_fem_set_potential(f, c->a->A_coil, err)) != VC_OK) {
        vc_error_prefix(err, "fem, coil field: ");
        c->a->have_coil = 0;
        return st;
    }
    c->a->have_coil = c->a->have_coil < 3 ? c->a->have_coil + 1 : 3;
    c->a->coil_x[0] = c->a->geom.position;
    out->L_H = coil_linkage(c) / c->I_ref;
    out->L_energy_H = 2.0 * c->mirror * c->l * vc_fem_energy(f) / (c->I_ref * c->I_ref);
    return VC_OK;
}

/* 5. the incremental inductance dpsi/di: one linear solve of the exact Newton
 * Jacobian at the main field (differential permeability, with the anisotropic
 * dnu/dB^2 term; FEMM's "incremental permeability" problem) for a unit coil
 * current. The Jacobian does not depend on the sources, so it is assembled with
 * the coil's sources only; the main field, if converged, is a zero of the full
 * residual, and the step is the field's response to 1 A more. */
static vc_status incremental(const run_ctx *c, const double *A_main, vc_fem_actuator_out *out,
                             vc_error *err)
{
    vc_fem *f = c->a->fem;
    int n = c->a->mesh->n_nodes;
    if (c->in->skip & VC_FEM_SKIP_INCREMENTAL) {
        out->L_incremental_H = NAN;
        return VC_OK;
    }
    vc_status st = coil_alone(c, 1.0, err);
    double *r = st == VC_OK ? malloc((size_t)n * sizeof *r) : NULL;
    if (st == VC_OK && !r)
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    /* on the main Newton's last factorisation: a few CG iterations, no factorisation */
    if (st == VC_OK)
        st = vc_fem_jacobian_solve(f, A_main, r, 0, linkage_rtol(c->in), c->in->solve.max_cg,
                                   err);
    if (st == VC_OK)
        st = vc_fem_set_potential(f, r, err);
    if (st == VC_OK)
        out->L_incremental_H = coil_linkage(c);
    free(r);
    if (st != VC_OK)
        vc_error_prefix(err, "fem, incremental inductance: ");
    return st;
}

/* 5b. the magnets' worst reverse field at the current: the main field when coupled
 * (or without current), else the magnets' field -+ the frozen coil field at I. */
static vc_status magnet_field(const run_ctx *c, const double *A_main, vc_fem_actuator_out *out,
                              vc_error *err)
{
    vc_fem *f = c->a->fem;
    int n = c->a->mesh->n_nodes, sup = c->quarter && c->I != 0.0;
    out->H_magnet_reverse_A_per_m = out->H_magnet_far_reverse_A_per_m = NAN;
    if ((sup && (c->in->skip & VC_FEM_SKIP_L)) || (c->in->skip & VC_FEM_SKIP_MAGNET))
        return VC_OK;
    double *A = malloc((size_t)n * sizeof *A);
    if (!A)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = VC_OK;
    for (int s = -1; s <= 1 && st == VC_OK; s += 2) {
        if (!sup && s < 0)
            continue;
        for (int i = 0; i < n; i++)
            A[i] = A_main[i] + (sup ? s * c->I / c->I_ref * c->a->A_coil[i] : 0.0);
        vc_fem_magnet_field mf;
        if ((st = vc_fem_set_potential(f, A, err)) == VC_OK &&
            (st = vc_fem_magnet_reverse_H(f, c->in->corner_exclude_m, &mf, err)) == VC_OK) {
            if (!(mf.H_reverse_A_per_m <= out->H_magnet_reverse_A_per_m)) {
                out->H_magnet_reverse_A_per_m = mf.H_reverse_A_per_m;
                memcpy(out->H_magnet_reverse_xy_m, mf.xy_m, sizeof mf.xy_m);
            }
            if (!(mf.H_far_reverse_A_per_m <= out->H_magnet_far_reverse_A_per_m)) {
                out->H_magnet_far_reverse_A_per_m = mf.H_far_reverse_A_per_m;
                memcpy(out->H_magnet_far_reverse_xy_m, mf.far_xy_m, sizeof mf.far_xy_m);
            }
        }
    }
    free(A);
    return st;
}

/* 5c. Kf along the key: the turns' overlap with the magnets and their ends' fringe
 * (fem_endeffect.c), from the main field's profile at the magnets' top end. */
static vc_status end_effect(const run_ctx *c, vc_fem_actuator_out *out, vc_error *err)
{
    const vc_mesh_geom *g = &c->a->geom;
    out->Kf_end_N_per_A = out->Kf_end_factor = out->end_b_end = NAN;
    if (c->nk > 1)
        return VC_OK;
    double yb = c->a->layout.bundle_y_m, yl = yb - g->coil_window - g->coil_height;
    vc_fem_end_in ei = {{1e-9, 0.5 * g->coil_thickness - 1e-9},
                        {yb - 0.5 * g->coil_height, yb + 0.5 * g->coil_height},
                        0.5 * g->magnet_gap + g->magnet_height, g->magnet_height,
                        g->coil_thickness + 2 * g->coil_clearance, c->l,
                        c->in->magnet_length_m > 0 ? c->in->magnet_length_m : c->l,
                        {yl - 0.5 * g->coil_height, yl + 0.5 * g->coil_height}, c->quarter};
    vc_fem_end_out eo;
    vc_status st = vc_fem_end_effect(c->a->fem, &ei, &eo, err);
    if (st != VC_OK)
        return st;
    out->Kf_end_factor = eo.factor;
    out->end_b_end = eo.b_end;
    return VC_OK;
}

/* 6. the magnets' own linkage with the coil (half and full models with current:
 * a magnets-only solve from the main field; without current the main field is
 * the magnets' own). */
static vc_status magnet_linkage(const run_ctx *c, double psi_main, vc_fem_actuator_out *out,
                                vc_error *err)
{
    if (c->quarter) {
        out->flux_linkage_magnet_Wb = 0.0;
        return VC_OK;
    }
    if (!c->coupled) {
        out->flux_linkage_magnet_Wb = psi_main;
        return VC_OK;
    }
    if (c->in->skip & VC_FEM_SKIP_LINKAGE) {
        out->flux_linkage_magnet_Wb = NAN;
        return VC_OK;
    }
    vc_status st = set_props(c->a, c->in, c->bh, 1, 0.0, err);
    if (st != VC_OK)
        return st;
    say(c->log, c->user, "fem: magnets alone (nonlinear, for their linkage with the coil)");
    vc_fem_solve_opts o = c->in->solve;
    o.warm_start = 1;
    if ((st = vc_fem_solve(c->a->fem, &o, NULL, c->log, c->user, err)) != VC_OK) {
        vc_error_prefix(err, "fem, magnets alone: ");
        return st;
    }
    out->flux_linkage_magnet_Wb = coil_linkage(c);
    return VC_OK;
}

/* 7. the figures that combine the steps: Kf, forces at I, the whole coil's L. */
static void finish(const run_ctx *c, double psi_main, vc_fem_actuator_out *out)
{
    const vc_mesh_geom *g = &c->a->geom;
    out->force_N = c->I != 0.0 ? out->Kf_lorentz_N_per_A * c->I : 0.0;
    out->force_stress_N = c->I != 0.0 ? out->Kf_stress_N_per_A * c->I : 0.0;
    /* at 0 A the magnets' force per ampere on both bundles (Lorentz with J per ampere):
     * 2 N l B_gap_mean_T over the upper bundle alone is the same only with the coil at the
     * field's centre (coil.rest_offset moves it off, docs/fem.md "Rest position") */
    out->Kf_N_per_A = c->I != 0.0 || isfinite(out->Kf_lorentz_N_per_A)
                          ? out->Kf_lorentz_N_per_A
                          : 2.0 * c->N * c->l * out->B_gap_mean_T;
    if (c->nk == 1) {
        out->key[0].x_center_m = 0.0;
        out->key[0].B_gap_mean_T = out->B_gap_mean_T;
        out->key[0].B_gap_center_T = out->B_gap_center_T;
        out->key[0].Kf_N_per_A = out->Kf_lorentz_N_per_A;
    } else {
        out->Kf_N_per_A = out->key[c->nk / 2].Kf_N_per_A;
    }
    out->flux_linkage_Wb = c->quarter ? out->L_H * c->I : psi_main;
    out->flux_linkage_coil_Wb = out->flux_linkage_Wb - out->flux_linkage_magnet_Wb;
    /* every key's coil has its own end turns; in series they add (their mutual
     * coupling through the air at the ends is left out) */
    const double key[5] = {c->N, c->l, g->coil_window, g->coil_height, g->coil_thickness};
    if (memcmp(key, c->a->end_in, sizeof key) != 0) {
        c->a->end_L_H = vc_fem_end_turn_L(c->N, c->l, g->coil_window, g->coil_height,
                                          g->coil_thickness);
        memcpy(c->a->end_in, key, sizeof key);
    }
    out->L_end_H = c->nk * c->a->end_L_H;
    out->L_total_H = out->L_H + out->L_end_H;
    out->L_incremental_total_H = out->L_incremental_H + out->L_end_H;
    out->Kf_end_N_per_A = out->Kf_N_per_A * out->Kf_end_factor;
}

static vc_status run(vc_fem_actuator *a, const vc_fem_actuator_in *in, vc_fem_actuator_out *out,
                     vc_log_fn log, void *user, vc_error *err)
{
    run_ctx c;
    double t0 = now_s(), psi_main = 0.0;
    vc_status st = setup(&c, a, in, out, err);
    if (st != VC_OK)
        return st;
    c.log = log;
    c.user = user;
    if ((st = main_field(&c, out, err)) != VC_OK || (st = gap_figures(&c, out, err)) != VC_OK ||
        (st = end_effect(&c, out, err)) != VC_OK ||
        (st = iron_figures(&c, out, err)) != VC_OK ||
        (st = main_forces(&c, out, &psi_main, err)) != VC_OK)
        return st;
    double *A_main = malloc((size_t)a->mesh->n_nodes * sizeof *A_main);
    if (!A_main)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    memcpy(A_main, vc_fem_potential(a->fem), (size_t)a->mesh->n_nodes * sizeof *A_main);
    /* the incremental step first, while the kept factorisation is the main Newton's */
    st = restore_main(&c, A_main, incremental(&c, A_main, out, err), err);
    if (st == VC_OK)
        st = restore_main(&c, A_main, coil_field(&c, out, err), err);
    if (st == VC_OK && !c.coupled && (in->skip & (VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS)))
        out->Kf_stress_N_per_A = NAN;
    else if (st == VC_OK && !c.coupled) {
        /* the interaction of the coil's field with the magnets' */
        double Fs[2];
        st = vc_fem_force_stress(a->fem, a->in_coil, 0.5 * a->geom.coil_clearance, a->A_coil, Fs,
                                 err);
        out->Kf_stress_N_per_A = c.mirror * c.l * Fs[1] / c.I_ref;
    }
    if (st == VC_OK && in->Br_T > 0.0)
        st = restore_main(&c, A_main, magnet_field(&c, A_main, out, err), err);
    if (st == VC_OK)
        st = restore_main(&c, A_main, magnet_linkage(&c, psi_main, out, err), err);
    free(A_main);
    if (st != VC_OK)
        return st;
    finish(&c, psi_main, out);
    out->solve_s = now_s() - t0;
    return VC_OK;
}

static vc_status alloc_parts(vc_fem_actuator *a, vc_error *err)
{
    vc_status st = vc_fem_new(a->mesh, &a->fem, err);
    if (st != VC_OK)
        return st;
    a->A_coil = calloc((size_t)a->mesh->n_nodes, sizeof *a->A_coil);
    a->A_coil_prev = calloc((size_t)a->mesh->n_nodes, sizeof *a->A_coil_prev);
    a->A_coil_prev2 = calloc((size_t)a->mesh->n_nodes, sizeof *a->A_coil_prev2);
    a->in_coil = calloc((size_t)a->mesh->n_regions, sizeof *a->in_coil);
    a->J_unit = calloc((size_t)a->mesh->n_regions, sizeof *a->J_unit);
    if (!a->A_coil || !a->A_coil_prev || !a->A_coil_prev2 || !a->in_coil || !a->J_unit)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    return VC_OK;
}

vc_status vc_fem_actuator_solve(const vc_fem_actuator_in *in, vc_fem_actuator_out *out,
                                vc_fem_actuator **act, vc_log_fn log, void *user,
                                vc_error *err)
{
    if (act)
        *act = NULL;
    memset(out, 0, sizeof *out);
    vc_status st = check_in(in, err);
    if (st != VC_OK)
        return st;
    vc_fem_actuator *a = calloc(1, sizeof *a);
    if (!a)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    a->geom = in->geom;
    vc_pslg *p = NULL;
    double t0 = now_s();
    say(log, user, "fem: meshing");
    st = vc_geom_build(&in->geom, &p, err);
    if (st == VC_OK)
        st = vc_mesh_generate(p, &in->mesh, &a->mesh, err);
    vc_pslg_free(&p);
    if (st == VC_OK && (st = vc_mesh_layout_build(&in->geom, &a->layout, err)) == VC_OK)
        st = vc_mesh_layout_check(&a->layout, a->mesh, err);
    out->mesh_s = now_s() - t0;
    if (st == VC_OK)
        st = alloc_parts(a, err);
    double t1 = now_s();
    vc_fem_actuator_in fine = *in;
    if (st == VC_OK && in->start) {
        st = vc_fem_interpolate_from(a->fem, in->start, err);
        fine.solve.warm_start = 1;
    } else if (st == VC_OK && in->nested && a->mesh->n_tri > 20000) {
        /* nested iteration: solve on a mesh with 4x the edge lengths, start the
         * fine Newton from its solution (Deuflhard, Newton Methods for Nonlinear
         * Problems, 2004, sec. 8.3: the coarse solution lies in the fine
         * problem's quadratic basin, so 3-4 steps remain instead of 8) */
        vc_fem_actuator_in cin = *in;
        cin.mesh.size_scale = 4.0 * (in->mesh.size_scale > 0 ? in->mesh.size_scale : 1.0);
        cin.nested = 0;
        /* only its field is used: none of the coarse mesh's figures */
        cin.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS |
                   VC_FEM_SKIP_INCREMENTAL | VC_FEM_SKIP_LINKAGE | VC_FEM_SKIP_CENTER |
                   VC_FEM_SKIP_MAGNET;
        vc_fem_actuator_out cout;
        vc_fem_actuator *c = NULL;
        say(log, user, "fem: coarse solve for the starting point");
        st = vc_fem_actuator_solve(&cin, &cout, &c, log, user, err);
        if (st == VC_OK && !in->iron && c->own_bh) {
            a->own_bh = c->own_bh; /* read once */
            c->own_bh = NULL;
        }
        if (st == VC_OK)
            st = vc_fem_interpolate_from(a->fem, c->fem, err);
        vc_fem_actuator_free(&c);
        fine.solve.warm_start = 1;
    }
    if (st == VC_OK)
        st = run(a, &fine, out, log, user, err);
    out->solve_s = now_s() - t1;
    out->mesh_s = a->mesh ? a->mesh->mesh_s : out->mesh_s;
    if (st != VC_OK || !act)
        vc_fem_actuator_free(&a);
    else
        *act = a;
    return st;
}

vc_status vc_fem_actuator_resolve(vc_fem_actuator *act, const vc_fem_actuator_in *in,
                                  vc_fem_actuator_out *out, vc_log_fn log, void *user,
                                  vc_error *err)
{
    memset(out, 0, sizeof *out);
    if (in->iron_path && !in->iron && act->own_bh)
        vc_fem_bh_free(&act->own_bh); /* the curve may have changed */
    vc_fem_actuator_in w = *in;
    w.solve.warm_start = vc_fem_potential(act->fem) != NULL; /* from the last solution */
    return run(act, &w, out, log, user, err);
}

const vc_mesh *vc_fem_actuator_mesh(const vc_fem_actuator *act)
{
    return act->mesh;
}

const vc_mesh_layout *vc_fem_actuator_layout(const vc_fem_actuator *act)
{
    return &act->layout;
}

vc_fem *vc_fem_actuator_engine(vc_fem_actuator *act)
{
    return act->fem;
}

void vc_fem_actuator_free(vc_fem_actuator **ap)
{
    if (!ap || !*ap)
        return;
    vc_fem_actuator *a = *ap;
    vc_fem_free(&a->fem);
    if (!a->mesh_borrowed)
        vc_mesh_free(&a->mesh);
    vc_fem_bh_free(&a->own_bh);
    free(a->A_coil);
    free(a->A_coil_prev);
    free(a->A_coil_prev2);
    free(a->in_coil);
    free(a->J_unit);
    free(a);
    *ap = NULL;
}

/* ------------------------------------------------ for the stroke sweep (fem_stroke.c) */

vc_status vc_fem_actuator_on_mesh(const vc_fem_actuator_in *in, vc_mesh *mesh,
                                  vc_fem_actuator **act, vc_error *err)
{
    *act = NULL;
    vc_status st = check_in(in, err);
    if (st != VC_OK)
        return st;
    vc_fem_actuator *a = calloc(1, sizeof *a);
    if (!a)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    a->geom = in->geom;
    a->mesh = mesh;
    a->mesh_borrowed = 1;
    if ((st = vc_mesh_layout_build(&in->geom, &a->layout, err)) == VC_OK &&
        (st = vc_mesh_layout_check(&a->layout, mesh, err)) == VC_OK)
        st = alloc_parts(a, err);
    if (st != VC_OK)
        vc_fem_actuator_free(&a);
    *act = a;
    return st;
}

vc_status vc_fem_actuator_run_at(vc_fem_actuator *a, const vc_fem_actuator_in *in,
                                 double position_m, vc_fem_actuator_out *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    a->geom = in->geom;
    a->geom.position = position_m;
    vc_status st = vc_mesh_layout_build(&a->geom, &a->layout, err);
    if (st == VC_OK)
        st = vc_mesh_layout_check(&a->layout, a->mesh, err);
    if (st != VC_OK)
        return st;
    vc_fem_actuator_in w = *in;
    w.geom = a->geom;
    w.solve.warm_start = vc_fem_potential(a->fem) != NULL; /* the last position's field */
    double t0 = now_s();
    st = run(a, &w, out, NULL, NULL, err);
    out->solve_s = now_s() - t0;
    return st;
}

double vc_fem_kf_along_key(const vc_fem_actuator_out *out)
{
    return isfinite(out->Kf_end_N_per_A) ? out->Kf_end_N_per_A : out->Kf_N_per_A;
}
