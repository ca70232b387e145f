/* mesh.c - mesh options, ownership and look-ups shared by the mesher and the readers. */
#include "mesh/mesh.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

void vc_mesh_opts_default(vc_mesh_opts *o)
{
    memset(o, 0, sizeof *o);
    /* CGAL's B = 0.125 (sin^2 of the angle): the largest bound for which
     * Delaunay refinement is guaranteed to terminate, about 20.7 degrees. */
    o->min_angle_bound_deg = 20.7;
    o->size_scale = 1.0;
    /* a guard, not a target: 2M triangles take ~6 s and ~0.5 GB in CGAL */
    o->max_triangles = 2000000;
    o->seed = 1;
}

void vc_mesh_free(vc_mesh **m)
{
    if (!m || !*m)
        return;
    free((*m)->xy);
    free((*m)->tri);
    free((*m)->tri_region);
    free((*m)->edge);
    free((*m)->edge_tag);
    free((*m)->region);
    free(*m);
    *m = NULL;
}

int vc_mesh_region_find(const vc_mesh *m, const char *name)
{
    if (!m || !name)
        return -1;
    for (int i = 0; i < m->n_regions; i++) {
        if (strncmp(m->region[i].name, name, sizeof m->region[i].name) == 0)
            return i;
    }
    return -1;
}

vc_status vc_mesh_build(const vc_mesh_geom *g, const vc_mesh_opts *o, vc_mesh **out,
                        vc_error *err)
{
    *out = NULL;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    vc_pslg *p = NULL;
    vc_status st = vc_geom_build(g, &p, err);
    if (st == VC_OK)
        st = vc_mesh_generate(p, o, out, err);
    vc_pslg_free(&p);
    if (st == VC_OK) {
        clock_gettime(CLOCK_MONOTONIC, &t1);
        (*out)->mesh_s = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    }
    return st;
}
