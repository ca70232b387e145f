/* fem_design.c - the FEM actuator's inputs for a design file's device. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "actuator/actuator.h"
#include "fem/fem_int.h"

void vc_fem_design_opts_default(vc_fem_design_opts *o)
{
    memset(o, 0, sizeof *o);
    o->symmetry = -1;
}

vc_status vc_fem_actuator_in_from_design(const vc_design *d, const vc_fem_design_opts *o,
                                         vc_fem_actuator_in *in, char *iron_path,
                                         size_t iron_size, vc_error *err)
{
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_fem_actuator_in_default(in);
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    vc_status st = vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    int n = strchr(d->iron.material, '/')
                ? snprintf(iron_path, iron_size, "%s", d->iron.material)
                : snprintf(iron_path, iron_size, "data/materials/%s.csv", d->iron.material);
    if (n < 0 || (size_t)n >= iron_size)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: the iron's B-H path is too long");
    if ((st = vc_mesh_geom_from_design(d, o->position_m, o->symmetry, &in->geom, err)) != VC_OK)
        return st;
    in->mesh.min_angle_bound_deg = d->fem.min_angle_rad * 180 / M_PI;
    in->mesh.size_scale = d->fem.size_scale;
    in->iron_path = iron_path;
    in->iron_mu_r = d->iron.mu_r;
    in->magnet_length_m = d->magnet.length_m;
    in->iron_length_m = d->iron.length_m;
    in->Br_T = vc_design_magnet_br(d); /* at magnet.temperature */
    in->mu_rec = d->magnet.mu_rec;
    in->turns = a.N;
    in->current_A = o->current_design ? a.i_design_A : o->current_A;
    in->length_m = d->coil.length_m;
    in->open_boundary = d->fem.outer == 1;
    in->corner_exclude_m = d->fem.corner_distance_m;
    in->solve.rtol = d->fem.newton_tol;
    in->solve.max_newton = d->fem.newton_max_iter;
    return VC_OK;
}
