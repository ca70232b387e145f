/* bench_mesh.c - meshing speed on the default quarter geometry at three densities (prints, never asserts). */
#include <stdio.h>
#include <stdlib.h>

#include "mesh/mesh.h"

/* size_scale values chosen to give about 10k, 70k and 250k triangles */
static const double scales[] = {1.0, 0.38, 0.2};

int main(int argc, char **argv)
{
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_pslg *p = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_geom_build(&g, &p, &err) != VC_OK) {
        fprintf(stderr, "bench_mesh: %s\n", err.msg);
        return 1;
    }
    int n = (int)(sizeof scales / sizeof scales[0]);
    double one = argc > 1 ? atof(argv[1]) : 0.0;
    printf("%-10s %10s %10s %10s %10s %12s\n", "size_scale", "triangles", "nodes", "min_deg",
           "mesh_s", "tri_per_s");
    for (int i = 0; i < (one > 0 ? 1 : n); i++) {
        vc_mesh_opts o;
        vc_mesh_opts_default(&o);
        o.size_scale = one > 0 ? one : scales[i];
        vc_mesh *m = NULL;
        if (vc_mesh_generate(p, &o, &m, &err) != VC_OK) {
            fprintf(stderr, "bench_mesh: %s\n", err.msg);
            vc_pslg_free(&p);
            return 1;
        }
        printf("%-10.3g %10d %10d %10.2f %10.3f %12.0f\n", o.size_scale, m->n_tri, m->n_nodes,
               m->min_angle_deg, m->mesh_s, (double)m->n_tri / m->mesh_s);
        vc_mesh_free(&m);
    }
    vc_pslg_free(&p);
    return 0;
}
