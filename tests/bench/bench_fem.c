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

/* size_scale values giving about 10k, 70k and 250k triangles (as bench_mesh.c) */
static const double scales[] = {0.91, 0.343, 0.181};

int vc_bench_getdp(const vc_mesh *m, const vc_fem_actuator_in *in, const vc_fem_bh *bh,
                   const char *dir, double *B_mean_T, double *solve_s, double *cpu_s, char *why,
                   int why_size);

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
    if (!o.warm_start)
        vc_fem_drop_factor(f); /* a cold solve: no factorisation carried over */
    if (vc_fem_solve(f, &o, info, NULL, NULL, err) != VC_OK)
        return 1;
    double B[2];
    vc_fem_region_mean_B(f, up, B, NULL);
    *Bmean = B[0];
    return 0;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The nested start as vc_fem_actuator_solve does it: mesh and solve the coarse
 * model (4x edge lengths), interpolate, Newton on the fine mesh from there.
 * Times everything after the fine mesh exists. */
static int solve_nested(vc_fem_actuator *act, const vc_fem_actuator_in *in0,
                        vc_fem_solve_info *info, double *Bmean, double *wall, double *cpu,
                        vc_error *err)
{
    double t0 = now_s(), c0 = cpu_now();
    vc_fem_actuator_in in = *in0;
    in.mesh.size_scale *= 4.0;
    in.nested = 0;
    vc_fem_actuator_out out;
    vc_fem_actuator *c = NULL;
    if (vc_fem_actuator_solve(&in, &out, &c, NULL, NULL, err) != VC_OK)
        return 1;
    vc_fem *f = vc_fem_actuator_engine(act);
    vc_fem_drop_factor(f);
    int bad = vc_fem_interpolate_from(f, vc_fem_actuator_engine(c), err) != VC_OK;
    vc_fem_actuator_free(&c);
    in = *in0;
    in.solve.warm_start = 1;
    bad = bad || solve_pm(act, &in, info, Bmean, err);
    *wall = now_s() - t0;
    *cpu = cpu_now() - c0;
    return bad;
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
    /* arguments: a size_scale to run alone; "--getdp-all" to run GetDP at 250k too
     * (about two minutes) */
    double one = 0.0;
    int getdp_all = 0;
    for (int a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--getdp-all"))
            getdp_all = 1;
        else
            one = atof(argv[a]);
    }
    printf("default design, quarter model, 1010 steel, Br 1.3 T, mu_rec 1.05, open boundary\n");
    printf("solve_s: the nonlinear magnets' solve from A = 0 (wall; cpu: process CPU time),\n"
           "  CHOLMOD analysis reused (analyse_s, once per mesh); refac_s: the same solve\n"
           "  refactoring at every Newton step; ratio: GetDP wall / ours (analysis + cold\n"
           "  solve; same mesh, A = 0 box)\n");
    printf("%-6s %9s %8s %8s %9s %8s %8s %6s %6s %6s %12s %9s %9s %8s\n", "scale", "triangles",
           "nodes", "mesh_s", "analyse_s", "solve_s", "cpu_s", "newton", "factor", "cg",
           "B_gap_mean_T", "refac_s", "getdp_s", "ratio");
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
        vc_fem_solve_info info3;
        double Bm3 = 0.0, nw = 0.0, nc = 0.0;
        if (solve_nested(act, &in, &info3, &Bm3, &nw, &nc, &err)) {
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
        double analyse_s = vc_fem_analyse_s(vc_fem_actuator_engine(act));
        char gd[64] = "-", ra[64] = "-";
        if (getdp && (i < 2 || getdp_all || one > 0)) {
            /* the same mesh with A = 0 on the far boundary, ours and GetDP's */
            vc_fem *f = vc_fem_actuator_engine(act);
            vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_DIRICHLET, NULL);
            vc_fem_solve_info id;
            double Bd = 0.0;
            in.solve.linear = VC_FEM_LIN_PCG;
            solve_pm(act, &in, &id, &Bd, &err); /* analysis for the new pattern */
            if (solve_pm(act, &in, &id, &Bd, &err)) {
                fprintf(stderr, "bench_fem: %s\n", err.msg);
                vc_fem_actuator_free(&act);
                vc_fem_bh_free(&bh);
                return 1;
            }
            double Bg = 0.0, ts = 0.0, tc = 0.0;
            char why[256] = "";
            char dir[256];
            snprintf(dir, sizeof dir, "build/bench/getdp_%d", i);
            double t0 = now_s();
            if (vc_bench_getdp(m, &in, bh, dir, &Bg, &ts, &tc, why, sizeof why) == 0) {
                snprintf(gd, sizeof gd, "%.3f", ts);
                double ours_w = id.solve_s + vc_fem_analyse_s(f);
                double ours_c = id.solve_cpu_s + vc_fem_analyse_s(f);
                snprintf(ra, sizeof ra, "%.1fx", ts / ours_w);
                printf("  getdp (A = 0 box, same mesh): B_gap_mean GetDP %.7f T, ours %.7f T, "
                       "difference %+.5f %%;\n    GetDP %.3f s wall (whole run; its CPU %.3f s), "
                       "ours (CHOLMOD analysis + cold Newton, %d steps) %.3f s wall, %.3f s CPU: "
                       "%.1fx wall, %.1fx CPU\n",
                       Bg, Bd, 100.0 * (Bd - Bg) / Bg, ts, tc, id.newton_iterations, ours_w,
                       ours_c, ts / ours_w, tc / ours_c);
                (void)t0;
            } else {
                printf("  getdp: %s\n", why);
            }
        }
        printf("%-6.3g %9d %8d %8.3f %9.3f %8.3f %8.3f %6d %6d %6d %12.6f %9.3f %9s %8s\n",
               in.mesh.size_scale, m->n_tri, m->n_nodes, out.mesh_s, analyse_s, info.solve_s,
               info.solve_cpu_s, info.newton_iterations, info.factorizations, info.cg_iterations,
               Bm, info2.solve_s, gd, ra);
        printf("  nested start (coarse mesh + solve + interpolation + fine Newton): %.3f s wall, "
               "%.3f s CPU; fine: %d Newton, %d factorisations, %d CG, B_gap_mean %.7f T "
               "(cold %.7f)\n",
               nw, nc, info3.newton_iterations, info3.factorizations, info3.cg_iterations, Bm3, Bm);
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

/* ---------------------------------------------------------------- GetDP
 * The same mesh (Gmsh 2.2, written here: physical tag region + 1 for
 * triangles, 100 + boundary tag for lines) and the same constitutive law: the
 * iron's nu(b^2) sampled from our curve at 400 points up to 5 T (GetDP
 * interpolates linearly between them), magnets nu0/mu_rec with Br, A = 0 on the
 * far boundary (GetDP's open boundary needs a shell region this mesh does not
 * have, so both sides use the Dirichlet box for this comparison), Neumann on
 * the cuts, Newton with the exact Jacobian (JacNL with 2 dnu/db2 b b^T). */
static int write_msh(const vc_mesh *m, const char *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return 1;
    fprintf(fp, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%d\n", m->n_nodes);
    for (int i = 0; i < m->n_nodes; i++)
        fprintf(fp, "%d %.17g %.17g 0\n", i + 1, m->xy[2 * i], m->xy[2 * i + 1]);
    int nl = 0;
    for (int k = 0; k < m->n_edges; k++)
        nl += m->edge_tag[k] != 0;
    fprintf(fp, "$EndNodes\n$Elements\n%d\n", m->n_tri + nl);
    int id = 1;
    for (int k = 0; k < m->n_edges; k++)
        if (m->edge_tag[k])
            fprintf(fp, "%d 1 2 %d %d %d %d\n", id++, 100 + m->edge_tag[k], 100 + m->edge_tag[k],
                    m->edge[2 * k] + 1, m->edge[2 * k + 1] + 1);
    for (int e = 0; e < m->n_tri; e++)
        fprintf(fp, "%d 2 2 %d %d %d %d %d\n", id++, m->tri_region[e] + 1, m->tri_region[e] + 1,
                m->tri[3 * e] + 1, m->tri[3 * e + 1] + 1, m->tri[3 * e + 2] + 1);
    fprintf(fp, "$EndElements\n");
    return fclose(fp) != 0;
}

static int write_pro(const vc_mesh *m, const vc_fem_actuator_in *in, const vc_fem_bh *bh,
                     const char *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return 1;
    int up = vc_mesh_region_find(m, "coil_upper");
    fprintf(fp, "// written by bench_fem.c: magnets-only field of the vcoil actuator\n");
    fprintf(fp, "Group {\n  Far = Region[{%d}];\n", 100 + VC_BND_FAR);
    fprintf(fp, "  CoilUp = Region[{%d}];\n", up + 1);
    fprintf(fp, "  Iron = Region[{");
    for (int r = 0, c = 0; r < m->n_regions; r++)
        if (m->region[r].kind == VC_REGION_IRON)
            fprintf(fp, "%s%d", c++ ? ", " : "", r + 1);
    fprintf(fp, "}];\n  Magnet = Region[{");
    for (int r = 0, c = 0; r < m->n_regions; r++)
        if (m->region[r].kind == VC_REGION_MAGNET)
            fprintf(fp, "%s%d", c++ ? ", " : "", r + 1);
    fprintf(fp, "}];\n  Domain = Region[{");
    for (int r = 0; r < m->n_regions; r++)
        fprintf(fp, "%s%d", r ? ", " : "", r + 1);
    fprintf(fp, "}];\n  DomainL = Region[{Domain, -Iron}];\n  Air = Region[{Domain, -Iron, -Magnet}];\n}\n");
    fprintf(fp, "Function {\n  mu0 = 4e-7 * Pi;\n  nu[Air] = 1 / mu0;\n");
    for (int r = 0; r < m->n_regions; r++)
        if (m->region[r].kind == VC_REGION_MAGNET)
            fprintf(fp, "  nu[Region[{%d}]] = 1 / (mu0 * %.17g);\n  br[Region[{%d}]] = Vector[%.17g, %.17g, 0];\n",
                    r + 1, in->mu_rec, r + 1, in->Br_T * m->region[r].mag_dir[0],
                    in->Br_T * m->region[r].mag_dir[1]);
    fprintf(fp, "  nub2_table = {");
    const int NP = 400;
    for (int k = 0; k < NP; k++) {
        double B = 5.0 * (double)k / (double)(NP - 1);
        fprintf(fp, "%s%.17g, %.17g", k ? ",\n    " : "", B * B, vc_fem_bh_nu(bh, B * B, NULL));
    }
    fprintf(fp, "};\n");
    fprintf(fp, "  nu[Iron] = InterpolationLinear[SquNorm[$1]]{ List[nub2_table] };\n");
    fprintf(fp, "  dnudb2[Iron] = dInterpolationLinear[SquNorm[$1]]{ List[nub2_table] };\n");
    fprintf(fp, "  dhdb_NL[Iron] = 2 * dnudb2[$1] * SquDyadicProduct[$1];\n}\n");
    fprintf(fp,
            "Constraint { { Name Dirichlet_a; Case { { Region Far; Value 0; } } } }\n"
            "Jacobian { { Name Vol; Case { { Region All; Jacobian Vol; } } } }\n"
            "Integration { { Name I1; Case { { Type Gauss; Case {\n"
            "  { GeoElement Triangle; NumberOfPoints 1; } { GeoElement Line; NumberOfPoints 1; } } } } } }\n"
            "FunctionSpace { { Name Hcurl_a; Type Form1P;\n"
            "  BasisFunction { { Name se; NameOfCoef ae; Function BF_PerpendicularEdge;\n"
            "    Support Domain; Entity NodesOf[All]; } }\n"
            "  Constraint { { NameOfCoef ae; EntityType NodesOf; NameOfConstraint Dirichlet_a; } } } }\n"
            "Formulation { { Name MagSta_a; Type FemEquation;\n"
            "  Quantity { { Name a; Type Local; NameOfSpace Hcurl_a; } }\n"
            "  Equation {\n"
            "    Galerkin { [ nu[] * Dof{d a}, {d a} ]; In DomainL; Jacobian Vol; Integration I1; }\n"
            "    Galerkin { [ nu[{d a}] * Dof{d a}, {d a} ]; In Iron; Jacobian Vol; Integration I1; }\n"
            "    Galerkin { JacNL[ dhdb_NL[{d a}] * Dof{d a}, {d a} ]; In Iron; Jacobian Vol; Integration I1; }\n"
            "    Galerkin { [ -nu[] * br[], {d a} ]; In Magnet; Jacobian Vol; Integration I1; }\n"
            "  } } }\n"
            "Resolution { { Name MagSta_a;\n"
            "  System { { Name A; NameOfFormulation MagSta_a; } }\n"
            "  Operation { InitSolution[A];\n"
            "    IterativeLoop[40, 1e-11, 1] { GenerateJac[A]; SolveJac[A]; }\n"
            "    SaveSolution[A]; } } }\n"
            "PostProcessing { { Name MagSta_a; NameOfFormulation MagSta_a;\n"
            "  Quantity {\n"
            "    { Name bx; Value { Integral { [ CompX[{d a}] ]; In CoilUp; Jacobian Vol; Integration I1; } } }\n"
            "    { Name area; Value { Integral { [ 1 ]; In CoilUp; Jacobian Vol; Integration I1; } } }\n"
            "  } } }\n"
            "PostOperation { { Name Get; NameOfPostProcessing MagSta_a;\n"
            "  Operation { Print[ bx[CoilUp], OnGlobal, Format Table, File \"bx.txt\" ];\n"
            "    Print[ area[CoilUp], OnGlobal, Format Table, File \"area.txt\" ]; } } }\n");
    return fclose(fp) != 0;
}

static int read_last_number(const char *path, double *v)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return 1;
    double x;
    int got = 0;
    while (fscanf(fp, "%lf", &x) == 1)
        got = 1, *v = x;
    fclose(fp);
    return !got;
}

int vc_bench_getdp(const vc_mesh *m, const vc_fem_actuator_in *in, const vc_fem_bh *bh,
                   const char *dir, double *B_mean_T, double *solve_s, double *cpu_s, char *why,
                   int why_size)
{
    char path[512], cmd[1536];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    if (system(cmd) != 0) {
        snprintf(why, (size_t)why_size, "cannot create %s", dir);
        return 1;
    }
    snprintf(path, sizeof path, "%s/act.msh", dir);
    if (write_msh(m, path)) {
        snprintf(why, (size_t)why_size, "cannot write %s", path);
        return 1;
    }
    snprintf(path, sizeof path, "%s/act.pro", dir);
    if (write_pro(m, in, bh, path)) {
        snprintf(why, (size_t)why_size, "cannot write %s", path);
        return 1;
    }
    snprintf(cmd, sizeof cmd,
             "cd '%s' && getdp act.pro -msh act.msh -solve MagSta_a -pos Get -v 3 > getdp.log 2>&1",
             dir);
    double t0 = now_s();
    int rc = system(cmd);
    *solve_s = now_s() - t0;
    double bx = 0, area = 0;
    char p1[600], p2[600];
    snprintf(p1, sizeof p1, "%s/bx.txt", dir);
    snprintf(p2, sizeof p2, "%s/area.txt", dir);
    if (rc != 0 || read_last_number(p1, &bx) || read_last_number(p2, &area) || !(area > 0)) {
        snprintf(why, (size_t)why_size, "getdp failed (exit %d): see %s/getdp.log", rc, dir);
        return 1;
    }
    *B_mean_T = bx / area;
    /* GetDP's own CPU time from its last "Stopped (..., CPU = x s" line */
    snprintf(p1, sizeof p1, "%s/getdp.log", dir);
    FILE *fp = fopen(p1, "r");
    char line[1024];
    while (fp && fgets(line, sizeof line, fp)) {
        const char *c = strstr(line, "CPU = ");
        if (strstr(line, "Stopped") && c)
            *cpu_s = atof(c + 6);
    }
    if (fp)
        fclose(fp);
    return 0;
}
