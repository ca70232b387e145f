/* mesh_design.c - the mesh geometry of a design file's device. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "mesh/mesh.h"

_Static_assert(VC_MESH_MAX_KEYS_DESIGN == VC_MESH_MAX_KEYS, "fem.keys range != mesh limit");

vc_status vc_mesh_geom_from_design(const vc_design *d, double position_m, int symmetry,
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
    g->magnet_thickness = a.D_m; /* the magnets fill the key width (src/actuator) */
    /* auto: the model's h_b + 2 overhang (no stroke here: the app layer sets the
     * profiles' one, src/app/app_common.c), the iron at least covering both */
    g->magnet_height = d->magnet.height_m > 0 ? d->magnet.height_m : a.magnet_height_m;
    g->magnet_gap = d->magnet.gap_m;
    g->iron_thickness = d->iron.thickness_m;
    g->iron_height = d->magnet.height_m > 0 ? d->iron.height_m
                                            : fmax(d->iron.height_m, 2 * a.magnet_height_m + d->magnet.gap_m);
    g->position = position_m;
    g->symmetry = (vc_symmetry)(symmetry >= 0 ? symmetry : d->fem.symmetry);
    g->outer_circle = d->fem.outer == 1;
    g->n_keys = d->fem.keys;
    g->h_gap = d->fem.h_gap_m;
    g->h_magnet = d->fem.h_magnet_m;
    g->h_iron = d->fem.h_iron_m;
    g->h_air = d->fem.h_air_m;
    g->h_far = d->fem.h_far_m;
    g->grading = d->fem.grading;
    if (d->fem.outer_radius_m > 0) {
        g->outer_radius = d->fem.outer_radius_m;
        return VC_OK;
    }
    /* auto: 5 times the device's half-extent (the larger of its half-width and
     * half-height), taken from the layout (the radius does not move the pieces) */
    vc_mesh_layout *l = malloc(sizeof *l);
    if (!l)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "geometry: out of memory");
    vc_mesh_geom whole = *g; /* the extent does not depend on the cut (nor does a
                                displaced coil in the quarter model matter here) */
    whole.symmetry = VC_SYM_FULL;
    whole.outer_radius = 1.0;
    st = vc_mesh_layout_build(&whole, l, err);
    if (st == VC_OK) {
        double half_w = l->extent_m[2], half_h = fmax(l->extent_m[3], -l->extent_m[1]);
        g->outer_radius = 5 * fmax(half_w, half_h);
    }
    free(l);
    return st;
}
