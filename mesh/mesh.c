/* mesh.c - mesh options, ownership and look-ups shared by the mesher and the readers. */
#include "mesh/mesh.h"

#include <stdlib.h>
#include <string.h>

void vc_mesh_opts_default(vc_mesh_opts *o)
{
    memset(o, 0, sizeof *o);
    /* CGAL's B = 0.125 (sin^2 of the angle): the largest bound for which
     * Delaunay refinement is guaranteed to terminate, about 20.7 degrees. */
    o->min_angle_bound_deg = 20.7;
    o->size_scale = 1.0;
    /* a guard, not a target: 2M triangles take ~6 s and ~0.5 GB in CGAL */
    o->max_triangles = 2000000;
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
