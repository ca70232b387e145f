/* bench_fem.c - the default design's nonlinear quarter model at three mesh
 * densities: mesh time, solve time, Newton steps, mean bundle field; and, where
 * gmsh and getdp are on PATH, the same mesh and B-H data solved by GetDP for the
 * ratio of solve times and the field difference. Prints, never asserts. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fem/fem.h"

/* size_scale values giving about 10k, 70k and 250k triangles (bench_mesh.c) */
static const double scales[] = {1.0, 0.38, 0.2};

int vc_bench_getdp(const vc_mesh *m, const vc_fem_actuator_in *in, const char *dir,
                   double *B_mean_T, double *solve_s, char *why, int why_size);

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The magnets' field only, to time the nonlinear solve alone. */
static int solve_pm(vc_fem_actuator *act, const vc_fem_actuator_in *in, vc_fem_solve_info *info,
                    double *Bmean, vc_error *err)
{
    vc_fem *f = vc_fem_actuator_engine(act);
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    int up = vc_mesh_region_find(m, "coil_upper");
    vc_fem_solve_opts o = in->solve;
    if (vc_fem_solve(f, &o, info, NULL, NULL, err) != VC_OK)
        return 1;
    double B[2];
    vc_fem_region_mean_B(f, up, B, NULL);
    *Bmean = B[0];
    return 0;
}

int main(int argc, char **argv)
{
    vc_error err;
    vc_error_clear(&err);
    vc_fem_bh *bh = NULL;
    if (vc_fem_bh_read("data/materials/1010.csv", &bh, &err) != VC_OK) {
        fprintf(stderr, "bench_fem: %s: %s\n", err.file, err.msg);
        return 1;
    }
    int getdp = system("command -v gmsh >/dev/null 2>&1 && command -v getdp >/dev/null 2>&1") == 0;
    int n = (int)(sizeof scales / sizeof scales[0]);
    double one = argc > 1 ? atof(argv[1]) : 0.0;
    printf("default design, quarter model, 1010 steel, Br 1.3 T, mu_rec 1.05, open boundary\n");
    printf("%-6s %9s %8s %8s %8s %6s %6s %6s %12s %10s %10s %10s\n", "scale", "triangles",
           "nodes", "mesh_s", "solve_s", "newton", "factor", "cg", "B_gap_mean_T", "refac_s",
           "getdp_s", "ratio");
    for (int i = 0; i < (one > 0 ? 1 : n); i++) {
        vc_fem_actuator_in in;
        vc_fem_actuator_in_default(&in);
        in.iron = bh;
        in.mesh.size_scale = one > 0 ? one : scales[i];
        vc_fem_actuator_out out;
        vc_fem_actuator *act = NULL;
        if (vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err) != VC_OK) {
            fprintf(stderr, "bench_fem: %s\n", err.msg);
            vc_fem_bh_free(&bh);
            return 1;
        }
        /* time the nonlinear solve alone from A = 0 (analysis reused: it is per mesh) */
        vc_fem_solve_info info, info2;
        double Bm = 0.0, Bm2 = 0.0;
        if (solve_pm(act, &in, &info, &Bm, &err)) {
            fprintf(stderr, "bench_fem: %s\n", err.msg);
            vc_fem_actuator_free(&act);
            vc_fem_bh_free(&bh);
            return 1;
        }
        in.solve.linear = VC_FEM_LIN_REFACTOR;
        if (solve_pm(act, &in, &info2, &Bm2, &err)) {
            fprintf(stderr, "bench_fem: %s\n", err.msg);
            vc_fem_actuator_free(&act);
            vc_fem_bh_free(&bh);
            return 1;
        }
        const vc_mesh *m = vc_fem_actuator_mesh(act);
        char gd[64] = "-", ra[64] = "-";
        if (getdp) {
            double Bg = 0.0, ts = 0.0;
            char why[256] = "";
            char dir[256];
            snprintf(dir, sizeof dir, "build/bench/getdp_%d", i);
            double t0 = now_s();
            if (vc_bench_getdp(m, &in, dir, &Bg, &ts, why, sizeof why) == 0) {
                snprintf(gd, sizeof gd, "%.3f", ts);
                snprintf(ra, sizeof ra, "%.1fx", ts / info.solve_s);
                printf("  getdp: B_gap_mean %.6f T, ours %.6f T, difference %+.4f %% "
                       "(GetDP run %.2f s incl. I/O)\n",
                       Bg, Bm, 100.0 * (Bm - Bg) / Bg, now_s() - t0);
            } else {
                printf("  getdp: %s\n", why);
            }
        }
        printf("%-6.3g %9d %8d %8.3f %8.3f %6d %6d %6d %12.6f %10.3f %10s %10s\n",
               in.mesh.size_scale, m->n_tri, m->n_nodes, out.mesh_s, info.solve_s,
               info.newton_iterations, info.factorizations, info.cg_iterations, Bm,
               info2.solve_s, gd, ra);
        printf("  fem keys: B_gap_center %.4f T, B_iron_max %.3f T (corner), far-from-corner "
               "%.3f T, wall at y=0 %.3f T, Kf %.3f N/A (Lorentz) %.3f N/A (stress), "
               "L %.3f mH (flux) %.3f mH (energy)\n",
               out.B_gap_center_T, out.B_iron_max_T, out.B_iron_far_max_T, out.B_wall_mid_T,
               out.Kf_lorentz_N_per_A, out.Kf_stress_N_per_A, 1e3 * out.L_H,
               1e3 * out.L_energy_H);
        fflush(stdout);
        vc_fem_actuator_free(&act);
    }
    vc_fem_bh_free(&bh);
    return 0;
}

int vc_bench_getdp(const vc_mesh *m, const vc_fem_actuator_in *in, const char *dir,
                   double *B_mean_T, double *solve_s, char *why, int why_size)
{
    (void)m, (void)in, (void)dir, (void)B_mean_T, (void)solve_s;
    snprintf(why, (size_t)why_size, "GetDP comparison not written yet");
    return 1;
}
