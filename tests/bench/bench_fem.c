/* bench_fem.c - the default design's nonlinear quarter model at three mesh
 * densities: mesh time, solve time, Newton steps, mean bundle field; and, where
 * gmsh and getdp are on PATH, the same mesh and B-H data solved by GetDP for the
 * ratio of solve times and the field difference. Prints, never asserts. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <gsl/gsl_errno.h>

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

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Runs per timed figure: the machine is shared, the fastest of REPEAT runs is
 * the least disturbed one (every run computes the same thing). */
enum { REPEAT = 3 };

typedef struct {
    double wall, cpu;       /* best of REPEAT */
    vc_fem_solve_info info; /* of the last run */
    double B_mean_T;
} timing;

static void keep_best(timing *t, double wall, double cpu)
{
    t->wall = fmin(t->wall, wall);
    t->cpu = fmin(t->cpu, cpu);
}

/* The magnets' field from A = 0 on the engine's mesh, analysis reused (it is
 * per mesh), no factorisation carried over: the cold nonlinear solve. */
static int solve_cold(vc_fem_actuator *act, const vc_fem_actuator_in *in, vc_fem_linear lin,
                      timing *t, vc_error *err)
{
    vc_fem *f = vc_fem_actuator_engine(act);
    int up = vc_mesh_region_find(vc_fem_actuator_mesh(act), "coil_upper");
    vc_fem_solve_opts o = in->solve;
    o.warm_start = 0;
    o.linear = lin;
    t->wall = t->cpu = HUGE_VAL;
    for (int r = 0; r < REPEAT; r++) {
        vc_fem_drop_factor(f);
        if (vc_fem_solve(f, &o, &t->info, NULL, NULL, err) != VC_OK)
            return 1;
        keep_best(t, t->info.solve_s, t->info.solve_cpu_s);
    }
    double B[2];
    vc_fem_region_mean_B(f, up, B, NULL);
    t->B_mean_T = B[0];
    return 0;
}

/* The nested start as vc_fem_actuator_solve does it by default above 20k
 * triangles: mesh and solve the coarse model (4x edge lengths), interpolate,
 * Newton on the fine mesh from there. Times everything after the fine mesh
 * and its analysis exist (the coarse mesh and its analysis included). */
static int solve_nested(vc_fem_actuator *act, const vc_fem_actuator_in *in0, timing *t,
                        vc_error *err)
{
    vc_fem *f = vc_fem_actuator_engine(act);
    int up = vc_mesh_region_find(vc_fem_actuator_mesh(act), "coil_upper");
    t->wall = t->cpu = HUGE_VAL;
    for (int r = 0; r < REPEAT; r++) {
        double t0 = now_s(), c0 = cpu_now();
        vc_fem_actuator_in in = *in0;
        in.mesh.size_scale *= 4.0;
        in.nested = 0;
        vc_fem_actuator_out out;
        vc_fem_actuator *c = NULL;
        if (vc_fem_actuator_solve(&in, &out, &c, NULL, NULL, err) != VC_OK)
            return 1;
        vc_fem_drop_factor(f);
        int bad = vc_fem_interpolate_from(f, vc_fem_actuator_engine(c), err) != VC_OK;
        vc_fem_actuator_free(&c);
        vc_fem_solve_opts o = in0->solve;
        o.warm_start = 1;
        bad = bad || vc_fem_solve(f, &o, &t->info, NULL, NULL, err) != VC_OK;
        if (bad)
            return 1;
        keep_best(t, now_s() - t0, cpu_now() - c0);
    }
    double B[2];
    vc_fem_region_mean_B(f, up, B, NULL);
    t->B_mean_T = B[0];
    return 0;
}

static const char *met(int ok)
{
    return ok ? "met" : "NOT met";
}

/* The figures the goals are judged on (the 70k-triangle run). */
typedef struct {
    int tri;
    double mesh, cold, nest, rc, rn, dB;
} goals;

/* The same mesh with A = 0 on the far boundary, ours and GetDP's (run i). */
static int compare_getdp(vc_fem_actuator *act, const vc_fem_actuator_in *in, const vc_fem_bh *bh,
                         int i, int is70, goals *g, vc_error *err)
{
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    vc_fem *f = vc_fem_actuator_engine(act);
    vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_DIRICHLET, NULL);
    vc_fem_actuator_in ib = *in;
    ib.open_boundary = 0;
    timing bc, bn;
    if (solve_cold(act, &ib, VC_FEM_LIN_PCG, &bc, err) || solve_nested(act, &ib, &bn, err))
        return 1;
    double an = vc_fem_analyse_s(f); /* the box pattern's analysis */
    double Bg = 0.0, ts = HUGE_VAL, tc = HUGE_VAL;
    char why[256] = "";
    char dir[256];
    snprintf(dir, sizeof dir, "build/bench/getdp_%d", i);
    int ok = 1;
    for (int r = 0; r < REPEAT && ok; r++) {
        double w = 0.0, c = 0.0;
        ok = vc_bench_getdp(m, in, bh, dir, &Bg, &w, &c, why, sizeof why) == 0;
        ts = fmin(ts, w);
        tc = fmin(tc, c);
    }
    if (!ok) {
        printf("  getdp: %s\n", why);
        return 0;
    }
    double dB = 100.0 * (bc.B_mean_T - Bg) / Bg;
    double rc = ts / (an + bc.wall), rn = ts / (an + bn.wall);
    printf("  GetDP, same mesh, A = 0 on the far boundary: B_gap_mean GetDP %.7f T, "
           "ours %.7f T, difference %+.5f %%\n", Bg, bc.B_mean_T, dB);
    printf("    GetDP %.3f s wall for the whole run (its CPU %.3f s); ours with the "
           "analysis (%.3f s): cold %.3f s (%d Newton) -> %.1fx, nested %.3f s -> "
           "%.1fx\n", ts, tc, an, an + bc.wall, bc.info.newton_iterations, rc, an + bn.wall, rn);
    if (is70) {
        g->rc = rc;
        g->rn = rn;
        g->dB = dB;
    }
    return 0;
}

/* One mesh scale: best-of-REPEAT meshing, the three solve paths, their figures. */
static int run_scale(const vc_fem_bh *bh, double scale, int i, int is70, int with_getdp, goals *g,
                     vc_error *err)
{
    vc_fem_actuator_in in;
    vc_fem_actuator_in_default(&in);
    in.iron = bh;
    in.mesh.size_scale = scale;
    vc_fem_actuator_out out;
    vc_fem_actuator *act = NULL;
    double mesh_s = HUGE_VAL;
    for (int r = 0; r < REPEAT; r++) {
        vc_fem_actuator_free(&act);
        if (vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, err) != VC_OK)
            return 1;
        mesh_s = fmin(mesh_s, out.mesh_s);
    }
    timing cold, nest, refac;
    if (solve_cold(act, &in, VC_FEM_LIN_PCG, &cold, err) || solve_nested(act, &in, &nest, err) ||
        solve_cold(act, &in, VC_FEM_LIN_REFACTOR, &refac, err)) {
        vc_fem_actuator_free(&act);
        return 1;
    }
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    printf("%-6.3g %8d %7d %7.3f %9.3f %6.3f(%.3f) %2d/%d/%-2d %6.3f(%.3f) %2d/%d %8.3f %12.7f\n",
           in.mesh.size_scale, m->n_tri, m->n_nodes, mesh_s, vc_fem_analyse_s(vc_fem_actuator_engine(act)),
           cold.wall, cold.cpu, cold.info.newton_iterations, cold.info.factorizations,
           cold.info.cg_iterations, nest.wall, nest.cpu, nest.info.newton_iterations,
           nest.info.factorizations, refac.wall, cold.B_mean_T);
    printf("  nested and cold fields agree: B_gap_mean %.9f vs %.9f T; fem keys: B_gap_center "
           "%.4f T, B_iron_max %.3f T (corner), far-from-corner %.3f T, wall at y=0 %.3f T, "
           "Kf %.3f N/A (Lorentz) %.3f N/A (stress), L %.3f mH (flux) %.3f mH (energy)\n",
           nest.B_mean_T, cold.B_mean_T, out.B_gap_center_T, out.B_iron_max_T,
           out.B_iron_far_max_T, out.B_wall_mid_T, out.Kf_lorentz_N_per_A,
           out.Kf_stress_N_per_A, 1e3 * out.L_H, 1e3 * out.L_energy_H);
    if (is70) {
        g->tri = m->n_tri;
        g->mesh = mesh_s;
        g->cold = cold.wall;
        g->nest = nest.wall;
    }
    int rc = with_getdp ? compare_getdp(act, &in, bh, i, is70, g, err) : 0;
    fflush(stdout);
    vc_fem_actuator_free(&act);
    return rc;
}

static void print_goals(const goals *g)
{
    printf("goals (set for 70k triangles), at %d triangles:\n", g->tri);
    printf("  nonlinear solve under 0.25 s: cold %.3f s %s, nested (the default path) %.3f s %s\n",
           g->cold, met(g->cold < 0.25), g->nest, met(g->nest < 0.25));
    printf("  meshing under 0.5 s: %.3f s %s\n", g->mesh, met(g->mesh < 0.5));
    if (!isnan(g->rc)) {
        printf("  >= 20x faster than GetDP: cold %.1fx %s, nested %.1fx %s\n", g->rc,
               met(g->rc >= 20), g->rn, met(g->rn >= 20));
        printf("  mean bundle field within 0.1 %% of GetDP: %+.5f %% %s\n", g->dB,
               met(fabs(g->dB) < 0.1));
    } else {
        printf("  GetDP comparison: not run (gmsh and getdp not on PATH)\n");
    }
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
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
     * (about two minutes per run) */
    double one = 0.0;
    int getdp_all = 0;
    for (int a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--getdp-all"))
            getdp_all = 1;
        else
            one = atof(argv[a]);
    }
    printf("default design, quarter model, 1010 steel, Br 1.3 T, mu_rec 1.05, open boundary;\n"
           "times are the best of %d runs, wall (cpu: this process's CPU time)\n", REPEAT);
    printf("  cold_s: the magnets' nonlinear solve from A = 0 (CHOLMOD analysis of the mesh\n"
           "    reused, analyse_s, once per mesh); nested_s: what vc_fem_actuator_solve does\n"
           "    above 20k triangles (coarse mesh + coarse solve + interpolation + fine Newton);\n"
           "    refac_s: the cold solve refactoring at every Newton step\n");
    printf("%-6s %8s %7s %7s %9s %13s %6s %13s %5s %8s %12s\n", "scale", "triangl", "nodes",
           "mesh_s", "analyse_s", "cold_s(cpu)", "N/F/CG", "nested_s(cpu)", "N/F", "refac_s",
           "B_gap_mean_T");
    goals g = {0, NAN, NAN, NAN, NAN, NAN, NAN};
    for (int i = 0; i < (one > 0 ? 1 : n); i++) {
        int with_getdp = getdp && (i < 2 || getdp_all || one > 0);
        if (run_scale(bh, one > 0 ? one : scales[i], i, one > 0 || i == 1, with_getdp, &g, &err)) {
            fprintf(stderr, "bench_fem: %s\n", err.msg);
            vc_fem_bh_free(&bh);
            return 1;
        }
    }
    if (!isnan(g.mesh))
        print_goals(&g);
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
