/* fem_axi_map.c - the field map of a round design: |B| and the flux function
 * psi = 2 pi r A_phi on a grid over the device, for the report's figure with
 * flux lines (docs/round.md, "vcoil run"). One coupled solve: the magnets and
 * the coil's current together (the operating field, armature reaction
 * included). Its own solve rather than a by-product of vc_fem_round_solve,
 * which frees its engine: one extra solve per run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

void vc_fem_round_map_free(vc_fem_round_map *map)
{
    free(map->absB_T);
    free(map->psi_Wb);
    map->absB_T = map->psi_Wb = NULL;
}

vc_status vc_fem_round_map_solve(const vc_design *d, double position_m, double current_A, int nx,
                                 int ny, vc_fem_round_map *map, vc_error *err)
{
    return vc_fem_round_map_solve_vtu(d, position_m, current_A, nx, ny, map, NULL, err);
}

/* |B| per node and per element of the solution into a VTK file (ParaView). */
static vc_status write_vtu(const vc_fem *f, const char *path, vc_error *err)
{
    const vc_mesh *m = vc_fem_mesh(f);
    double *nb = malloc((size_t)m->n_nodes * sizeof *nb), *cb = malloc((size_t)m->n_tri * sizeof *cb);
    vc_status st;
    if (!nb || !cb) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (VTK)");
    } else {
        vc_fem_node_absB(f, nb);
        vc_fem_element_absB(f, cb);
        st = vc_mesh_write_vtu(m, path, "absB_T", nb, "absB_T", cb, err);
    }
    free(nb);
    free(cb);
    return st;
}

vc_status vc_fem_round_map_solve_vtu(const vc_design *d, double position_m, double current_A,
                                     int nx, int ny, vc_fem_round_map *map, const char *vtu_path,
                                     vc_error *err)
{
    memset(map, 0, sizeof *map);
    if (nx < 2 || ny < 2 || nx > 2000 || ny > 2000)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "field map: %d x %d samples", nx, ny);
    vc_axi_geom g;
    vc_status st = vc_mesh_axi_geom_from_design(d, position_m, &g, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    /* the window: the pieces plus a fifth of the device's size around them */
    double rmax = 0.0, zlo = HUGE_VAL, zhi = -HUGE_VAL;
    for (int k = 0; k < g.n_pieces; k++) {
        const double *q = g.piece[k].rect_m;
        rmax = fmax(rmax, q[2]);
        zlo = fmin(zlo, q[1]);
        zhi = fmax(zhi, q[3]);
        double c[5][2] = {{q[0], q[1]}, {q[2], q[1]}, {q[2], q[3]}, {q[0], q[3]}, {q[0], q[1]}};
        for (int e = 0; e < 4 && map->n_seg < 16 * 24 / 4; e++) {
            double *s = map->seg + 4 * map->n_seg++;
            s[0] = c[e][0];
            s[1] = c[e][1];
            s[2] = c[e + 1][0];
            s[3] = c[e + 1][1];
        }
    }
    double margin = 0.2 * fmax(rmax, zhi - zlo);
    map->nx = nx;
    map->ny = ny;
    map->r1_m = fmin(rmax + margin, g.r_far);
    map->z0_m = fmax(zlo - margin, -g.z_far);
    map->z1_m = fmin(zhi + margin, g.z_far);
    vc_pslg *p = NULL;
    vc_mesh *m = NULL;
    vc_fem *f = NULL;
    vc_fem_bh *bh = NULL;
    if ((st = vc_geom_axi_build(&g, &p, err)) != VC_OK)
        return st;
    vc_mesh_opts mo;
    vc_mesh_opts_default(&mo);
    mo.min_angle_bound_deg = d->fem.min_angle_rad * 180 / M_PI;
    mo.size_scale = d->fem.size_scale;
    st = vc_mesh_generate(p, &mo, &m, err);
    vc_pslg_free(&p);
    if (st != VC_OK)
        return st;
    char path[VC_PATH_MAX + 64];
    if (d->files.iron[0])
        snprintf(path, sizeof path, "%s", d->files.iron);
    else if (strchr(d->iron.material, '/'))
        snprintf(path, sizeof path, "%s", d->iron.material);
    else
        snprintf(path, sizeof path, "data/materials/%s.csv", d->iron.material);
    if ((!(d->iron.mu_r > 0.0) && (st = vc_fem_bh_read(path, &bh, err)) != VC_OK) ||
        (st = vc_fem_new(m, &f, err)) != VC_OK)
        goto done;
    if (g.far_circle && (st = vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, err)) != VC_OK)
        goto done;
    const vc_axi_piece *cp = &g.piece[VC_AXI_COIL];
    double S = (cp->rect_m[2] - cp->rect_m[0]) * (cp->rect_m[3] - cp->rect_m[1]);
    if ((st = vc_fem_round_materials(f, d, bh, vc_design_magnet_br(d), vc_fem_round_turns(d) * current_A / S, err)) != VC_OK)
        goto done;
    vc_fem_solve_opts o;
    vc_fem_solve_opts_default(&o);
    o.rtol = d->fem.newton_tol;
    o.max_newton = d->fem.newton_max_iter;
    vc_fem_solve_info info;
    if ((st = vc_fem_solve(f, &o, &info, NULL, NULL, err)) != VC_OK ||
        (vtu_path && (st = write_vtu(f, vtu_path, err)) != VC_OK))
        goto done;
    size_t n = (size_t)nx * (size_t)ny;
    map->absB_T = malloc(n * sizeof *map->absB_T);
    map->psi_Wb = malloc(n * sizeof *map->psi_Wb);
    if (!map->absB_T || !map->psi_Wb) {
        vc_fem_round_map_free(map);
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (field map)");
        goto done;
    }
    if ((st = vc_fem_sample_grid(f, 0.0, map->r1_m, nx, map->z0_m, map->z1_m, ny, map->absB_T,
                                 map->psi_Wb, err)) != VC_OK) {
        vc_fem_round_map_free(map);
        goto done;
    }
    /* a = -A_phi (fem_axi.c): psi = 2 pi r A_phi = -2 pi r a */
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double r = map->r1_m * i / (nx - 1);
            map->psi_Wb[(size_t)j * (size_t)nx + (size_t)i] *= -2.0 * M_PI * r;
        }
done:
    vc_fem_free(&f);
    vc_fem_bh_free(&bh);
    vc_mesh_free(&m);
    return st;
}
