/* bench_mesh.c - meshing speed on the default quarter geometry at three densities (prints, never asserts). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "mesh/mesh.h"

/* size_scale values that give about 10k, 70k and 250k triangles on the default
 * quarter model (measured: 10020, 69802, 249346); a run with one argument
 * meshes at that scale only. */
static const double scales[] = {0.91, 0.343, 0.181};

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
    /* mesh_s is wall time (what the goal is about); cpu_s is this process's CPU
     * time, which stays meaningful when other jobs share the two cores */
    printf("%-10s %10s %10s %10s %10s %10s %12s\n", "size_scale", "triangles", "nodes",
           "min_deg", "mesh_s", "cpu_s", "tri_per_s");
    for (int i = 0; i < (one > 0 ? 1 : n); i++) {
        vc_mesh_opts o;
        vc_mesh_opts_default(&o);
        o.size_scale = one > 0 ? one : scales[i];
        /* best of REPEAT runs: the machine is shared, the fastest run is the
         * one least disturbed (the mesh itself is identical every time) */
        enum { REPEAT = 3 };
        double wall = 1e300, cpu = 1e300;
        int n_tri = 0, n_nodes = 0;
        double min_angle = 0.0;
        for (int r = 0; r < REPEAT; r++) {
            vc_mesh *m = NULL;
            struct timespec c0, c1;
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
            vc_status st = vc_mesh_generate(p, &o, &m, &err);
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
            if (st != VC_OK) {
                fprintf(stderr, "bench_mesh: %s\n", err.msg);
                vc_pslg_free(&p);
                return 1;
            }
            double c = (double)(c1.tv_sec - c0.tv_sec) + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec);
            cpu = c < cpu ? c : cpu;
            wall = m->mesh_s < wall ? m->mesh_s : wall;
            n_tri = m->n_tri;
            n_nodes = m->n_nodes;
            min_angle = m->min_angle_deg;
            vc_mesh_free(&m);
        }
        printf("%-10.3g %10d %10d %10.2f %10.3f %10.3f %12.0f\n", o.size_scale, n_tri, n_nodes,
               min_angle, wall, cpu, (double)n_tri / wall);
        if (one <= 0 && i == 1)
            printf("  (goal: 70k triangles in under 0.5 s: %s)\n", wall < 0.5 ? "met" : "NOT met");
    }
    vc_pslg_free(&p);
    return 0;
}
