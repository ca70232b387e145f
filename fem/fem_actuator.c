/* fem_actuator.c - the voice-coil actuator through FEM: mesh, solve, the docs/architecture.md
 * `fem` figures.
 *
 * Models (docs/architecture.md, "FEM"): the quarter model solves the magnets' field
 * with Neumann on both cuts, then the coil's own field with the permeability
 * frozen at that operating point and A = 0 on y = 0 (the coil current is odd in
 * y); the half and full models solve magnets and coil together. Results are
 * for the full device: integrals of quantities even under the mirrors are
 * multiplied by `mirror` (4, 2, 1).
 *
 * Force: Lorentz F = N I l (<Bx>_upper - <Bx>_lower) generalised to
 * F = l int J Bx dS (Jackson eq. 5.12), cross-checked by the weighted Maxwell
 * stress (fem_post.c) on the coil bundles. Inductance: flux linkage of the
 * frozen-permeability coil field, psi = (l / I) int J A dS, L = psi / I
 * (Hammond, "Electromagnetism for Engineers", ch. 6; active length only, end
 * turns excluded), and from its energy, L = 2 W / I^2. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fem/fem_int.h"

struct vc_fem_actuator {
    vc_mesh_geom geom;
    vc_mesh *mesh;
    vc_fem *fem;         /* the main field (magnets, or magnets + coil) */
    vc_fem_bh *own_bh;   /* read from iron_path */
    double *A_coil;      /* frozen-permeability coil field at I_ref */
    int *in_coil;        /* n_regions flags */
    double *J_unit;      /* n_regions: J per ampere */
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
            p.material = VC_FEM_MAT_BH;
            p.bh = bh;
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

/* Gap centre of key k in a row, the expression of mesh/geometry.c (so the
 * middle key of an odd row sits at exactly x = 0). */
static double key_x(const vc_mesh_geom *g, int k)
{
    const int nk = g->n_keys > 1 ? g->n_keys : 1;
    double face = 0.5 * g->coil_thickness + g->coil_clearance;
    double pitch = 2.0 * face + g->magnet_thickness;
    return ((double)k - 0.5 * (double)(nk - 1)) * pitch;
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
static vc_status row_keys(vc_fem_actuator *a, const vc_fem_actuator_in *in, double yc,
                          vc_fem_actuator_out *out, vc_error *err)
{
    const vc_mesh *m = a->mesh;
    const vc_mesh_geom *g = &a->geom;
    const int nk = g->n_keys;
    double S_full = 2.0 * g->coil_thickness * g->coil_height;
    double *J = calloc((size_t)m->n_regions, sizeof *J);
    int *in_k = calloc((size_t)m->n_regions, sizeof *in_k);
    vc_status st = VC_OK;
    if (!J || !in_k) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int k = 0; k < nk && st == VC_OK; k++) {
        int km = key_x(g, k) < 0.0 && g->symmetry != VC_SYM_FULL ? nk - 1 - k : k;
        char name[32];
        snprintf(name, sizeof name, "coil_upper_%d", km);
        int ru = vc_mesh_region_find(m, name);
        snprintf(name, sizeof name, "coil_lower_%d", km);
        int rl = vc_mesh_region_find(m, name);
        if (ru < 0) {
            st = vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: the mesh has no coil_upper_%d "
                              "region", km);
            break;
        }
        double Bm[2], Au = 0.0, Al = 0.0, Bc[2], F[2];
        vc_fem_region_mean_B(a->fem, ru, Bm, &Au);
        double x = key_x(g, km);
        if ((st = vc_fem_B_at(a->fem, x != 0.0 ? x : 1e-9, yc, Bc, err)) != VC_OK)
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
        out->key[k].x_center_m = key_x(g, k);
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
    if (in->open_boundary && !in->geom.outer_circle)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "fem: the open boundary needs a circular outer boundary");
    return VC_OK;
}

static vc_status run(vc_fem_actuator *a, const vc_fem_actuator_in *in, vc_fem_actuator_out *out,
                     vc_log_fn log, void *user, vc_error *err)
{
    vc_status st = check_in(in, err);
    if (st != VC_OK)
        return st;
    const vc_mesh *m = a->mesh;
    const vc_mesh_geom *g = &a->geom;
    double t0 = now_s();
    const vc_fem_bh *bh = in->iron;
    if (!bh) {
        if (!a->own_bh) {
            if (!in->iron_path)
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: no iron B-H curve given");
            if ((st = vc_fem_bh_read(in->iron_path, &a->own_bh, err)) != VC_OK)
                return st;
        }
        bh = a->own_bh;
    }
    int quarter = g->symmetry == VC_SYM_QUARTER;
    int mirror = quarter ? 4 : g->symmetry == VC_SYM_HALF ? 2 : 1;
    double I = in->current_A, l = in->length_m, N = in->turns;
    int coupled = !quarter && I != 0.0;
    double I_ref = I != 0.0 ? I : 1.0;
    out->mirror = mirror;
    out->nodes = m->n_nodes;
    out->triangles = m->n_tri;
    vc_fem *f = a->fem;
    vc_fem_bc far = in->open_boundary ? VC_FEM_BC_OPEN : VC_FEM_BC_DIRICHLET;
    const int nk = g->n_keys > 1 ? g->n_keys : 1;
    int upper = nk > 1 ? -1 : vc_mesh_region_find(m, "coil_upper");
    if (nk == 1 && upper < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: the mesh has no coil_upper region");

    /* 1. the main field */
    vc_fem_set_frozen(f, 0, NULL);
    if ((st = set_props(a, in, bh, 1, coupled ? I : 0.0, err)) != VC_OK ||
        (st = vc_fem_set_bc(f, VC_BND_SYM_X, VC_FEM_BC_NEUMANN, err)) != VC_OK ||
        (st = vc_fem_set_bc(f, VC_BND_SYM_Y, VC_FEM_BC_NEUMANN, err)) != VC_OK ||
        (st = vc_fem_set_bc(f, VC_BND_FAR, far, err)) != VC_OK)
        return st;
    say(log, user, coupled ? "fem: magnets and coil (nonlinear)" : "fem: magnets (nonlinear)");
    vc_fem_solve_info info;
    st = vc_fem_solve(f, &in->solve, &info, log, user, err);
    out->newton_iterations = info.newton_iterations;
    out->residual = info.residual;
    if (st != VC_OK) {
        vc_error_prefix(err, "fem, %s field: ", coupled ? "coupled" : "magnets'");
        return st;
    }
    /* 2. gap and iron figures */
    double yc = 0.5 * g->coil_window + 0.5 * g->coil_height + g->position, Bc[2];
    out->n_keys = nk;
    if (nk == 1) {
        double Bm[2];
        vc_fem_region_mean_B(f, upper, Bm, NULL);
        out->B_gap_mean_T = Bm[0];
        if ((st = vc_fem_B_at(f, 1e-9, yc, Bc, err)) != VC_OK)
            return st;
        out->B_gap_center_T = Bc[0];
    } else if ((st = row_keys(a, in, yc, out, err)) != VC_OK) {
        return st;
    }
    out->B_iron_max_T = out->B_iron_far_max_T = 0.0;
    int iron_right = -1;
    for (int r = 0; r < m->n_regions; r++) {
        if (m->region[r].kind != VC_REGION_IRON)
            continue;
        if (!strcmp(m->region[r].name, "iron_right"))
            iron_right = r;
        double b, xy[2];
        if ((st = vc_fem_region_peak_B(f, r, 0.0, &b, xy, err)) != VC_OK)
            return st;
        if (b > out->B_iron_max_T) {
            out->B_iron_max_T = b;
            out->B_iron_max_xy_m[0] = xy[0];
            out->B_iron_max_xy_m[1] = xy[1];
        }
        if (vc_fem_region_peak_B(f, r, in->corner_exclude_m, &b, xy, NULL) == VC_OK &&
            b > out->B_iron_far_max_T) {
            out->B_iron_far_max_T = b;
            out->B_iron_far_max_xy_m[0] = xy[0];
            out->B_iron_far_max_xy_m[1] = xy[1];
        }
    }
    out->B_wall_mid_T = NAN;
    if (iron_right >= 0) {
        /* mean |B| across the wall at y = 0: the flux it carries over its thickness */
        enum { NS = 201 };
        double *B = malloc(2 * NS * sizeof *B);
        if (!B)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        double xi0 = 0.5 * g->coil_thickness + g->coil_clearance + g->magnet_thickness;
        if (nk > 1) /* the right wall backs the last magnet column (mesh/geometry.c) */
            xi0 = key_x(g, nk - 1) + (0.5 * g->coil_thickness + g->coil_clearance) +
                  g->magnet_thickness;
        double xi1 = xi0 + g->iron_thickness, s = 0.0;
        st = vc_fem_B_line(f, xi0 + 1e-9, 1e-9, xi1 - 1e-9, 1e-9, NS, NULL, B, err);
        for (int k = 0; k < NS && st == VC_OK; k++)
            s += (k == 0 || k == NS - 1 ? 0.5 : 1.0) * hypot(B[2 * k], B[2 * k + 1]);
        free(B);
        if (st != VC_OK)
            return st;
        out->B_wall_mid_T = s / (NS - 1);
    }
    /* 3. forces on the main field */
    double F[2], Fs[2];
    double shell = 0.5 * g->coil_clearance;
    if (coupled) {
        vc_fem_force_lorentz(f, a->in_coil, NULL, F);
        if ((st = vc_fem_force_stress(f, a->in_coil, shell, NULL, Fs, err)) != VC_OK)
            return st;
        out->Kf_lorentz_N_per_A = mirror * l * F[1] / I;
        out->Kf_stress_N_per_A = mirror * l * Fs[1] / I;
    } else {
        vc_fem_force_lorentz(f, a->in_coil, a->J_unit, F);
        out->Kf_lorentz_N_per_A = mirror * l * F[1];
    }
    /* flux linkage of the main field: N/S l sum sign int A (odd part vanishes in
     * the quarter model by symmetry: the magnets' A is even in y) */
    double psi_main = 0.0;
    if (!quarter)
        for (int r = 0; r < m->n_regions; r++)
            if (a->in_coil[r])
                psi_main += mirror * l * a->J_unit[r] * vc_fem_region_integral_A(f, r);
    /* 4. the coil's own field with frozen permeability, at I_ref */
    const double *Am = vc_fem_potential(f);
    double *A_main = malloc((size_t)m->n_nodes * sizeof *A_main);
    if (!A_main)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    memcpy(A_main, Am, (size_t)m->n_nodes * sizeof *A_main);
    if ((st = vc_fem_set_frozen(f, 1, err)) != VC_OK || (st = set_props(a, in, bh, 0, I_ref, err)) != VC_OK ||
        (quarter && (st = vc_fem_set_bc(f, VC_BND_SYM_Y, VC_FEM_BC_DIRICHLET, err)) != VC_OK))
        goto restore;
    say(log, user, "fem: coil field (frozen permeability)");
    vc_fem_solve_info ci;
    vc_fem_solve_opts co = in->solve;
    co.warm_start = 0;
    if ((st = vc_fem_solve(f, &co, &ci, log, user, err)) != VC_OK) {
        vc_error_prefix(err, "fem, coil field: ");
        goto restore;
    }
    memcpy(a->A_coil, vc_fem_potential(f), (size_t)m->n_nodes * sizeof *a->A_coil);
    double psi_c = 0.0;
    for (int r = 0; r < m->n_regions; r++)
        if (a->in_coil[r])
            psi_c += mirror * l * a->J_unit[r] * vc_fem_region_integral_A(f, r);
    out->L_H = psi_c / I_ref;
    out->L_energy_H = 2.0 * mirror * l * vc_fem_energy(f) / (I_ref * I_ref);
restore:
    /* back to the main field for post-processing and plots */
    vc_fem_set_frozen(f, 0, NULL);
    {
        vc_error e2;
        vc_status s2 = set_props(a, in, bh, 1, coupled ? I : 0.0, &e2);
        if (s2 == VC_OK)
            s2 = vc_fem_set_bc(f, VC_BND_SYM_Y, VC_FEM_BC_NEUMANN, &e2);
        if (s2 == VC_OK)
            s2 = vc_fem_set_potential(f, A_main, &e2);
        if (st == VC_OK && s2 != VC_OK) {
            st = s2;
            if (err)
                *err = e2;
        }
    }
    free(A_main);
    if (st != VC_OK)
        return st;
    if (!coupled) {
        if ((st = vc_fem_force_stress(f, a->in_coil, shell, a->A_coil, Fs, err)) != VC_OK)
            return st;
        out->Kf_stress_N_per_A = mirror * l * Fs[1] / I_ref;
    }
    out->force_N = I != 0.0 ? out->Kf_lorentz_N_per_A * I : 0.0;
    out->force_stress_N = I != 0.0 ? out->Kf_stress_N_per_A * I : 0.0;
    out->Kf_N_per_A = I != 0.0 ? out->Kf_lorentz_N_per_A : 2.0 * N * l * out->B_gap_mean_T;
    if (nk == 1) {
        out->key[0].x_center_m = 0.0;
        out->key[0].B_gap_mean_T = out->B_gap_mean_T;
        out->key[0].B_gap_center_T = out->B_gap_center_T;
        out->key[0].Kf_N_per_A = out->Kf_lorentz_N_per_A;
    } else {
        out->Kf_N_per_A = out->key[nk / 2].Kf_N_per_A;
    }
    out->flux_linkage_Wb = quarter ? out->L_H * I : psi_main;
    out->solve_s = now_s() - t0;
    return VC_OK;
}

static vc_status alloc_parts(vc_fem_actuator *a, vc_error *err)
{
    vc_status st = vc_fem_new(a->mesh, &a->fem, err);
    if (st != VC_OK)
        return st;
    a->A_coil = calloc((size_t)a->mesh->n_nodes, sizeof *a->A_coil);
    a->in_coil = calloc((size_t)a->mesh->n_regions, sizeof *a->in_coil);
    a->J_unit = calloc((size_t)a->mesh->n_regions, sizeof *a->J_unit);
    if (!a->A_coil || !a->in_coil || !a->J_unit)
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
    out->mesh_s = now_s() - t0;
    if (st == VC_OK)
        st = alloc_parts(a, err);
    double t1 = now_s();
    vc_fem_actuator_in fine = *in;
    if (st == VC_OK && in->nested && a->mesh->n_tri > 20000) {
        /* nested iteration: solve on a mesh with 4x the edge lengths, start the
         * fine Newton from its solution (Deuflhard, Newton Methods for Nonlinear
         * Problems, 2004, sec. 8.3: the coarse solution lies in the fine
         * problem's quadratic basin, so 3-4 steps remain instead of 8) */
        vc_fem_actuator_in cin = *in;
        cin.mesh.size_scale = 4.0 * (in->mesh.size_scale > 0 ? in->mesh.size_scale : 1.0);
        cin.nested = 0;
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
    vc_mesh_free(&a->mesh);
    vc_fem_bh_free(&a->own_bh);
    free(a->A_coil);
    free(a->in_coil);
    free(a->J_unit);
    free(a);
    *ap = NULL;
}
