/* cli_geom.c - the mesh geometry of a design (mesh/ knows no design files). */
#include <math.h>
#include <string.h>

#include "actuator/actuator.h"
#include "cli/cli.h"

_Static_assert(VC_MESH_MAX_KEYS_DESIGN == VC_MESH_MAX_KEYS, "fem.keys range != mesh limit");

vc_status vc_cli_mesh_geom(const vc_design *d, double position_m, int symmetry,
                           vc_mesh_geom *g, vc_error *err)
{
    vc_mesh_geom_default(g);
    vc_actuator_params p;
    double hb, lb;
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    vc_actuator a;
    vc_status st = vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    g->coil_thickness = lb;
    g->coil_height = hb;
    g->coil_window = d->coil.window_m;
    g->coil_clearance = d->coil.clearance_m;
    g->magnet_thickness = a.D_m;
    g->magnet_height = d->magnet.height_m;
    g->magnet_gap = d->magnet.gap_m;
    g->iron_thickness = d->iron.thickness_m;
    g->iron_height = d->iron.height_m;
    g->position = position_m;
    g->symmetry = (vc_symmetry)(symmetry >= 0 ? symmetry : d->fem.symmetry);
    g->outer_circle = d->fem.outer == 1;
    g->n_keys = d->fem.keys;
    /* auto: 5 times the device's half-extent (the larger of its half-width and half-height) */
    double half_w = lb / 2 + d->coil.clearance_m + a.D_m + d->iron.thickness_m;
    if (d->fem.keys > 1) /* a row: (N - 1) / 2 pitches of gap + magnet more (mesh/geometry.c) */
        half_w += 0.5 * (d->fem.keys - 1) * (lb + 2 * d->coil.clearance_m + a.D_m);
    double half_h = fmax(fmax(d->iron.height_m / 2, d->magnet.gap_m / 2 + d->magnet.height_m),
                         d->coil.window_m / 2 + hb + fabs(position_m));
    g->outer_radius = d->fem.outer_radius_m > 0 ? d->fem.outer_radius_m : 5 * fmax(half_w, half_h);
    g->h_gap = d->fem.h_gap_m;
    g->h_magnet = d->fem.h_magnet_m;
    g->h_iron = d->fem.h_iron_m;
    g->h_air = d->fem.h_air_m;
    g->h_far = d->fem.h_far_m;
    g->grading = d->fem.grading;
    return VC_OK;
}
