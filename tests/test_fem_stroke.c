/* test_fem_stroke.c - the sliding mesh of a stroke sweep (mesh/mesh_slide.c) and the
 * sweep on it (fem/fem_stroke.c): the mesh's conservation identities at large
 * displacements, agreement with re-meshed solves, smoothness of Kf(x), the same bits
 * for any number of jobs, and rejected input. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/design.h"
#include "fem/fem.h"

#define STROKE 5e-3

/* The default design's half (or another) model at rest, at the design current. */
static void design_in_sym(vc_fem_actuator_in *in, char *iron, size_t n, vc_symmetry sym)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    vc_fem_design_opts o;
    vc_fem_design_opts_default(&o);
    o.symmetry = (int)sym;
    o.current_design = 1;
    assert_int_equal(vc_fem_actuator_in_from_design(&df->d, &o, in, iron, n, &err), VC_OK);
    vc_design_free(&df);
}

static void design_in(vc_fem_actuator_in *in, char *iron, size_t n)
{
    design_in_sym(in, iron, n, VC_SYM_HALF);
}

static double tri_area(const vc_mesh *m, int e)
{
    const int *t = m->tri + 3 * e;
    const double *a = m->xy + 2 * t[0], *b = m->xy + 2 * t[1], *c = m->xy + 2 * t[2];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
}

static int has_pair(const int *p, int n, int i, int j)
{
    if (i > j) {
        int t = i;
        i = j;
        j = t;
    }
    for (int k = 0; k < n; k++)
        if (p[2 * k] == i && p[2 * k + 1] == j)
            return 1;
    return 0;
}

/* At every displacement up to the stroke: the triangles still tile the same domain
 * (their areas sum to the base mesh's: the band fills exactly what the column leaves),
 * every coil node has moved by exactly dy (the bundles translate rigidly, so their
 * area and current density are exact), nodes outside the column stay put, no angle
 * falls below 10 degrees, and the band's edges are among the pairs for those
 * displacements. A displacement larger than the stretch zone folds the air and is
 * refused; a mesh without the cut is refused. */
static void slide_mesh(vc_symmetry sym)
{
    vc_fem_actuator_in in;
    char iron[600];
    design_in_sym(&in, iron, sizeof iron, sym);
    if (sym == VC_SYM_FULL)
        in.mesh.size_scale = 2.0; /* twice the nodes otherwise */
    const vc_mesh_geom *g = &in.geom;
    double yc1 = 0.5 * g->coil_window + g->coil_height;
    vc_mesh_slide_opts so = {vc_mesh_cut_x(g), yc1, yc1 + 3 * STROKE,
                             sym == VC_SYM_FULL ? 2 : 1, 0, 0.0, 0.0, 0.0};
    vc_mesh_geom gc = *g;
    gc.cut_half_height_m = so.y_cut_m;
    gc.gap_half_height_m = yc1 + STROKE;
    vc_mesh *base = NULL, *plain = NULL;
    vc_error err;
    assert_int_equal(vc_mesh_build(&gc, &in.mesh, &base, &err), VC_OK);
    double A0 = 0.0;
    for (int e = 0; e < base->n_tri; e++)
        A0 += tri_area(base, e);
    vc_mesh_slide *sl = NULL;
    assert_int_equal(vc_mesh_slide_new(base, &so, &sl, &err), VC_OK);
    const vc_mesh *m = vc_mesh_slide_mesh(sl);
    const double dys[4] = {-STROKE, -0.3e-3, 2.6e-3, STROKE};
    int *pairs = NULL, np = 0;
    assert_int_equal(vc_mesh_slide_pairs(sl, dys, 4, &pairs, &np, &err), VC_OK);
    for (int k = 0; k < 4; k++) {
        assert_int_equal(vc_mesh_slide_move(sl, dys[k], &err), VC_OK);
        double A = 0.0, worst = 0.0;
        for (int e = 0; e < m->n_tri; e++) {
            A += tri_area(m, e);
            const int *t = m->tri + 3 * e;
            for (int a = 0; a < 3; a++) {
                if (t[a] >= base->n_nodes)
                    continue;
                double dy = m->xy[2 * t[a] + 1] - base->xy[2 * t[a] + 1];
                if (m->region[m->tri_region[e]].kind == VC_REGION_COIL)
                    worst = fmax(worst, fabs(dy - dys[k]));
                if (fabs(base->xy[2 * t[a]]) > so.x_cut_m * 1.0001 && t[a] < base->n_nodes)
                    assert_true(dy == 0.0 && m->xy[2 * t[a]] == base->xy[2 * t[a]]);
            }
            if (e >= vc_mesh_slide_band_first(sl))
                for (int a = 0; a < 3; a++)
                    assert_true(has_pair(pairs, np, t[a], t[(a + 1) % 3]));
        }
        printf("# %s, dy %+.2f mm: area %.3e of the base's off, coil nodes off by %.1e m, "
               "min angle %.1f deg\n", vc_symmetry_str(sym), dys[k] * 1e3, A / A0 - 1, worst,
               vc_mesh_slide_min_angle(sl));
        assert_true(fabs(A / A0 - 1) < 1e-12);
        assert_true(worst < 1e-15);
        assert_true(vc_mesh_slide_min_angle(sl) > 10.0);
    }
    assert_int_equal(vc_mesh_slide_move(sl, 1.6 * (so.y_cut_m - so.y_rigid_m), &err),
                     VC_ERR_NUMERIC);
    free(pairs);
    vc_mesh_slide_free(&sl);
    assert_int_equal(vc_mesh_build(g, &in.mesh, &plain, &err), VC_OK);
    assert_int_equal(vc_mesh_slide_new(plain, &so, &sl, &err), VC_ERR_INPUT);
    assert_null(sl);
    vc_mesh_free(&plain);
    vc_mesh_free(&base);
}

/* The next of a fixed-seed sequence in [0, 1) (no global state). */
static double rnd01(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* A locator built at rest and updated after each move of the sliding mesh (the band
 * re-connected, the column moved) gives the same triangle and the same barycentric
 * bits as one rebuilt on the moved mesh: at 4000 random points over the domain and at
 * every node and edge midpoint (the ties a walk could break otherwise), walking from
 * the stale grid and from the last answer. Inside the domain the walk never gives up
 * (-2: rebuild); outside it says -1 or gives up, never a triangle. */
static void test_slide_locator(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    char iron[600];
    design_in_sym(&in, iron, sizeof iron, VC_SYM_HALF);
    const vc_mesh_geom *g = &in.geom;
    double yc1 = 0.5 * g->coil_window + g->coil_height;
    vc_mesh_slide_opts so = {vc_mesh_cut_x(g), yc1, yc1 + 3 * STROKE, 1, 0, 0.0, 0.0, 0.0};
    vc_mesh_geom gc = *g;
    gc.cut_half_height_m = so.y_cut_m;
    gc.gap_half_height_m = yc1 + STROKE;
    vc_mesh *base = NULL;
    vc_mesh_slide *sl = NULL;
    vc_mesh_locator *moved = NULL, *fresh = NULL;
    vc_error err;
    assert_int_equal(vc_mesh_build(&gc, &in.mesh, &base, &err), VC_OK);
    assert_int_equal(vc_mesh_slide_new(base, &so, &sl, &err), VC_OK);
    const vc_mesh *m = vc_mesh_slide_mesh(sl);
    assert_int_equal(vc_mesh_slide_move(sl, 0.0, &err), VC_OK);
    assert_int_equal(vc_mesh_locator_new(m, &moved, &err), VC_OK);
    double xa = HUGE_VAL, xb = -HUGE_VAL, ya = HUGE_VAL, yb = -HUGE_VAL;
    for (int i = 0; i < m->n_nodes; i++) {
        xa = fmin(xa, m->xy[2 * i]), xb = fmax(xb, m->xy[2 * i]);
        ya = fmin(ya, m->xy[2 * i + 1]), yb = fmax(yb, m->xy[2 * i + 1]);
    }
    const double dys[4] = {0.25e-3, 1.7e-3, -STROKE, STROKE};
    uint64_t seed = 2026;
    long n_same = 0;
    for (int k = 0; k < 4; k++) {
        assert_int_equal(vc_mesh_slide_move(sl, dys[k], &err), VC_OK);
        assert_int_equal(vc_mesh_locator_update(moved, m, &err), VC_OK);
        assert_int_equal(vc_mesh_locator_new(m, &fresh, &err), VC_OK);
        int hint = 0;
        for (int q = 0; q < 4000 + m->n_tri; q++) {
            double x, y;
            if (q < 4000) {
                x = xa + (xb - xa) * rnd01(&seed);
                y = ya + (yb - ya) * rnd01(&seed);
            } else { /* a corner, then an edge midpoint */
                int t = q - 4000, j = t % 3;
                const double *a = m->xy + 2 * m->tri[3 * t + j],
                             *b = m->xy + 2 * m->tri[3 * t + (j + 1) % 3];
                double w = (t % 2) ? 0.5 : 0.0;
                x = a[0] + w * (b[0] - a[0]);
                y = a[1] + w * (b[1] - a[1]);
            }
            double b0[3], b1[3], b2[3];
            int t0 = vc_mesh_locate(fresh, x, y, b0);
            int t1 = vc_mesh_locate(moved, x, y, b1);
            int t2 = vc_mesh_locate_near(moved, hint, x, y, b2);
            /* outside the mesh (-1, the domain is not convex) a walk may give up */
            if (t0 >= 0 ? t1 != t0 || t2 != t0 : t1 >= 0 || t2 >= 0)
                fail_msg("dy %g mm, point (%.9g, %.9g): rebuilt %d, from the grid %d, walked %d",
                         dys[k] * 1e3, x, y, t0, t1, t2);
            if (t0 >= 0) {
                assert_memory_equal(b0, b1, sizeof b0);
                assert_memory_equal(b0, b2, sizeof b0);
                hint = t0;
                n_same++;
            }
        }
        vc_mesh_locator_free(&fresh);
    }
    printf("# %ld located points: the updated locator's answers are the rebuilt one's\n",
           n_same);
    assert_true(n_same > 4 * (long)m->n_tri);
    vc_mesh_locator_free(&moved);
    vc_mesh_slide_free(&sl);
    vc_mesh_free(&base);
}

static void test_slide_mesh(void **state)
{
    (void)state;
    slide_mesh(VC_SYM_HALF);
    slide_mesh(VC_SYM_FULL); /* two cuts, the left one zipped clockwise */
}

static void sweep(const vc_fem_actuator_in *in, const double *x, int n, int remesh, int jobs,
                  int chains, vc_fem_actuator_out *out, vc_fem_stroke_info *info)
{
    vc_fem_stroke_opts o;
    vc_fem_stroke_opts_default(&o);
    o.remesh = remesh;
    o.jobs = jobs;
    o.chains = chains;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_fem_stroke_solve(in, x, n, &o, out, info, &err);
    if (st != VC_OK)
        printf("# %s\n", err.msg);
    assert_int_equal(st, VC_OK);
}

/* The k-th difference's largest magnitude over n values. */
static double max_diff(const double *y, int n, int k)
{
    double d[128], m = 0.0;
    memcpy(d, y, (size_t)n * sizeof *d);
    for (int q = 0; q < k; q++)
        for (int i = 0; i + 1 < n - q; i++)
            d[i] = d[i + 1] - d[i];
    for (int i = 0; i < n - k; i++)
        m = fmax(m, fabs(d[i]));
    return m;
}

/* 41 positions over +-5 mm on the sliding mesh against five positions meshed on their
 * own (the previous method): Kf within 0.05 %. Kf(x) smooth: the re-meshed sweep's
 * noise shows in the fifth difference (1.6e-4 of Kf(0)); the sliding mesh's is below
 * 5e-5, and its third difference is the curve's own (it falls as the cube of the step:
 * docs/fem.md "Stroke sweeps"). The skipped figures are NaN. */
static void test_sweep_agrees_smooth(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    char iron[600];
    design_in(&in, iron, sizeof iron);
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_INCREMENTAL | VC_FEM_SKIP_LINKAGE |
              VC_FEM_SKIP_CENTER;
    enum { N = 41 };
    double x[N], kf[N];
    for (int i = 0; i < N; i++)
        x[i] = -STROKE + 2 * STROKE * i / (N - 1);
    vc_fem_actuator_out *out = calloc(N, sizeof *out), ref[5];
    vc_fem_stroke_info info;
    sweep(&in, x, N, 0, 2, 2, out, &info);
    assert_int_equal(info.sliding, 1);
    printf("# sliding mesh: %d triangles, min angle %.1f deg; %ld Newton steps, %ld "
           "factorisations, %ld CG iterations, %ld analyses\n", info.triangles,
           info.min_angle_deg, info.count[VC_FEM_COUNT_NEWTON], info.count[VC_FEM_COUNT_FACTOR],
           info.count[VC_FEM_COUNT_CG], info.count[VC_FEM_COUNT_ANALYSE]);
    assert_true(info.min_angle_deg > 10.0);
    for (int i = 0; i < N; i++)
        kf[i] = out[i].Kf_N_per_A;
    const int at[5] = {0, 10, 20, 31, 40};
    double xr[5];
    for (int k = 0; k < 5; k++)
        xr[k] = x[at[k]];
    vc_fem_actuator_in rin = in;
    rin.skip = 0;
    sweep(&rin, xr, 5, 1, 1, 1, ref, &info);
    assert_int_equal(info.sliding, 0);
    for (int k = 0; k < 5; k++) {
        double d = kf[at[k]] / ref[k].Kf_N_per_A - 1;
        printf("# x %+.2f mm: Kf %.5f N/A sliding, %.5f re-meshed (%+.4f %%)\n", xr[k] * 1e3,
               kf[at[k]], ref[k].Kf_N_per_A, 100 * d);
        assert_true(fabs(d) < 5e-4);
        assert_true(isfinite(ref[k].B_iron_max_T));
    }
    double c = kf[N / 2], d3 = max_diff(kf, N, 3) / c, d5 = max_diff(kf, N, 5) / c;
    printf("# Kf(x): third difference %.2e, fifth %.2e of Kf(0)\n", d3, d5);
    assert_true(d5 < 5e-5);
    assert_true(isnan(out[0].B_iron_max_T) && isnan(out[0].L_H) && isnan(out[0].B_gap_center_T));
    free(out);
}

/* Kf(x)'s third difference over 41 positions is the curve's own, h^3 d3Kf/dx3: halving
 * the step (81 positions over +-5 mm) divides it by 5.2 (1.37e-4 -> 2.65e-5 of Kf(0);
 * 8 for h^3 alone, the rest the band's re-zipping, about 2e-6 of Kf: docs/fem.md "Stroke
 * sweeps"), where re-meshing noise (1.6e-4 at any step) would leave it near 1; the fifth
 * difference stays below 5e-5 at 41 positions and 1e-4 at 81 (re-meshed: 1.6e-4 at 41). */
static void test_sweep_third_difference_scaling(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    char iron[600];
    design_in(&in, iron, sizeof iron);
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_INCREMENTAL | VC_FEM_SKIP_LINKAGE |
              VC_FEM_SKIP_CENTER | VC_FEM_SKIP_MAGNET;
    enum { N1 = 41, N2 = 81 };
    double x[N2], kf[N2], d3[2], d5[2];
    vc_fem_actuator_out *out = calloc(N2, sizeof *out);
    vc_fem_stroke_info info;
    for (int k = 0; k < 2; k++) {
        int n = k ? N2 : N1;
        for (int i = 0; i < n; i++)
            x[i] = -STROKE + 2 * STROKE * i / (n - 1);
        sweep(&in, x, n, 0, 2, 2, out, &info);
        for (int i = 0; i < n; i++)
            kf[i] = out[i].Kf_N_per_A;
        d3[k] = max_diff(kf, n, 3) / kf[n / 2];
        d5[k] = max_diff(kf, n, 5) / kf[n / 2];
        printf("# %d positions: Kf third difference %.3e, fifth %.3e of Kf(0)\n", n, d3[k], d5[k]);
    }
    printf("# third difference ratio 41 / 81 positions: %.2f (h^3: 8)\n", d3[0] / d3[1]);
    assert_true(d3[0] / d3[1] > 4.0 && d3[0] / d3[1] < 12.0);
    assert_true(d3[1] < 4e-5);
    assert_true(d5[0] < 5e-5 && d5[1] < 1e-4);
    free(out);
}

/* The same bits for 1, 2 and 3 jobs (the chains fix the arithmetic; the secant L's CG
 * starts from its chain's last positions), and a different chain count changes results
 * only at the solver's tolerance. */
static void test_sweep_jobs(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    char iron[600];
    design_in(&in, iron, sizeof iron);
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_LINKAGE | VC_FEM_SKIP_MAGNET; /* Le and the secant
                                                    L from each chain's last positions */
    enum { N = 9 };
    double x[N];
    for (int i = 0; i < N; i++)
        x[i] = -2e-3 + 4e-3 * i / (N - 1);
    vc_fem_actuator_out o1[N], o2[N], o3[N], oc[N];
    vc_fem_stroke_info info;
    sweep(&in, x, N, 0, 1, 3, o1, &info);
    sweep(&in, x, N, 0, 2, 3, o2, &info);
    sweep(&in, x, N, 0, 3, 3, o3, &info);
    sweep(&in, x, N, 0, 1, 1, oc, &info);
    for (int i = 0; i < N; i++) {
        assert_memory_equal(&o1[i].force_N, &o2[i].force_N, sizeof(double));
        assert_memory_equal(&o1[i].force_N, &o3[i].force_N, sizeof(double));
        assert_memory_equal(&o1[i].force_stress_N, &o3[i].force_stress_N, sizeof(double));
        assert_memory_equal(&o1[i].B_gap_center_T, &o2[i].B_gap_center_T, sizeof(double));
        assert_memory_equal(&o1[i].L_H, &o3[i].L_H, sizeof(double));
        assert_memory_equal(&o1[i].L_incremental_H, &o2[i].L_incremental_H, sizeof(double));
        assert_true(fabs(oc[i].force_N / o1[i].force_N - 1) < 1e-8);
    }
}

/* The round model's sliding mesh (two cuts at mid-clearance, the column between them
 * slid axially, the air under the coil ending at the cup bottom): the triangles tile
 * the same domain at every displacement, the coil's nodes move by exactly dy, nodes
 * outside the column stay put, angles stay above 10 degrees at a third of the zone
 * under the coil, and a displacement through the cup bottom is refused. */
static void test_round_slide_mesh(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/round_vca.ini", NULL, 0, &df, &err), VC_OK);
    vc_axi_geom g;
    double gz, gr[2];
    assert_int_equal(vc_mesh_axi_geom_from_design(&df->d, 0.0, &g, &gz, gr, &err), VC_OK);
    const double *c = g.piece[VC_AXI_COIL].rect_m;
    double floor_z = g.piece[VC_AXI_CUP_BOTTOM].rect_m[3], below = c[1] - floor_z;
    vc_mesh_slide_opts so = {0.5 * (c[2] + gr[1]), c[3], c[3] + 3 * STROKE, 2, 1, floor_z, c[1],
                             0.5 * (gr[0] + c[0])};
    g.n_cuts = 2;
    g.cut_r_m[0] = so.x_cut_m;
    g.cut_r_m[1] = so.x_cut2_m;
    g.cut_z_m[0] = floor_z;
    g.cut_z_m[1] = so.y_cut_m;
    g.cut_h_m = df->d.fem.h_gap_m;
    vc_pslg *p = NULL;
    vc_mesh *base = NULL;
    vc_mesh_opts mo;
    vc_mesh_opts_default(&mo);
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_OK);
    assert_int_equal(vc_mesh_generate(p, &mo, &base, &err), VC_OK);
    vc_pslg_free(&p);
    double A0 = 0.0;
    for (int e = 0; e < base->n_tri; e++)
        A0 += tri_area(base, e);
    vc_mesh_slide *sl = NULL;
    assert_int_equal(vc_mesh_slide_new(base, &so, &sl, &err), VC_OK);
    const vc_mesh *m = vc_mesh_slide_mesh(sl);
    const double dys[4] = {-below / 3, -0.4e-3, 0.9e-3, below / 3};
    int *pairs = NULL, np = 0;
    assert_int_equal(vc_mesh_slide_pairs(sl, dys, 4, &pairs, &np, &err), VC_OK);
    for (int k = 0; k < 4; k++) {
        assert_int_equal(vc_mesh_slide_move(sl, dys[k], &err), VC_OK);
        double A = 0.0, worst = 0.0;
        for (int e = 0; e < m->n_tri; e++) {
            A += tri_area(m, e);
            const int *t = m->tri + 3 * e;
            for (int a = 0; a < 3 && e < base->n_tri; a++) {
                if (t[a] >= base->n_nodes)
                    continue;
                double dy = m->xy[2 * t[a] + 1] - base->xy[2 * t[a] + 1], r = base->xy[2 * t[a]];
                if (m->region[m->tri_region[e]].kind == VC_REGION_COIL)
                    worst = fmax(worst, fabs(dy - dys[k]));
                if (r > so.x_cut_m * 1.0001 || r < so.x_cut2_m * 0.9999)
                    assert_true(dy == 0.0 && m->xy[2 * t[a]] == r);
            }
            if (e >= vc_mesh_slide_band_first(sl))
                for (int a = 0; a < 3; a++)
                    assert_true(has_pair(pairs, np, t[a], t[(a + 1) % 3]));
        }
        printf("# round, dy %+.2f mm: area %.3e of the base's off, coil nodes off by %.1e m, "
               "min angle %.1f deg\n", dys[k] * 1e3, A / A0 - 1, worst,
               vc_mesh_slide_min_angle(sl));
        assert_true(fabs(A / A0 - 1) < 1e-12);
        assert_true(worst < 1e-15);
        assert_true(vc_mesh_slide_min_angle(sl) > 10.0);
    }
    assert_int_equal(vc_mesh_slide_move(sl, -1.01 * below, &err), VC_ERR_NUMERIC);
    free(pairs);
    vc_mesh_slide_free(&sl);
    vc_mesh_free(&base);
    vc_design_free(&df);
}

/* The round sliding sweep (vc_fem_round_stroke_solve): 41 positions over +-5 mm on 1 and
 * 2 threads give the same bits; they run as several chains on more than one mesh (the air
 * under the coil ends at the cup bottom). Bl, Le and the Lorentz force agree with every
 * position meshed on its own within 0.25 %, which is the re-meshed default's own error:
 * against a fine mesh (fem.size_scale 0.5, 45k triangles) the sliding Bl is within 0.1 %
 * at -3.5, 0 and +3.5 mm and closer than the re-meshed one (the sweep's cuts refine the
 * clearances; docs/fem.md "Stroke sweeps"). Bl(x) is smoother: its fifth difference is
 * below half the re-meshed sweep's. With remesh set it is the previous method bit for
 * bit. */
static void test_round_sliding(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/round_vca.ini", NULL, 0, &df, &err), VC_OK);
    enum { N = 41 };
    double x[N];
    for (int i = 0; i < N; i++)
        x[i] = -STROKE + 2 * STROKE * i / (N - 1);
    vc_fem_round_out *a = calloc(3 * N, sizeof *a), *b = a + N, *ref = a + 2 * N;
    vc_fem_stroke_opts o;
    vc_fem_stroke_opts_default(&o);
    vc_fem_stroke_info info;
    o.jobs = 1;
    assert_int_equal(vc_fem_round_stroke_solve(&df->d, x, N, 1, 0.0, &o, a, &info, &err), VC_OK);
    assert_int_equal(info.sliding, 1);
    printf("# round sliding: %d chains, min angle %.1f deg; %ld Newton steps, %ld "
           "factorisations, %ld CG iterations, %ld analyses\n", info.chains, info.min_angle_deg,
           info.count[VC_FEM_COUNT_NEWTON], info.count[VC_FEM_COUNT_FACTOR],
           info.count[VC_FEM_COUNT_CG], info.count[VC_FEM_COUNT_ANALYSE]);
    assert_true(info.chains > 1 && info.chains < N / 2);
    assert_true(info.min_angle_deg > 10.0);
    o.jobs = 2;
    assert_int_equal(vc_fem_round_stroke_solve(&df->d, x, N, 1, 0.0, &o, b, &info, &err), VC_OK);
    assert_int_equal(vc_fem_round_stroke(&df->d, x, N, 1, 0.0, 2, ref, &err), VC_OK);
    double wb = 0.0, wl = 0.0, wf = 0.0;
    for (int i = 0; i < N; i++) {
        assert_memory_equal(&a[i].Kf_N_per_A, &b[i].Kf_N_per_A, sizeof(double));
        assert_memory_equal(&a[i].L_H, &b[i].L_H, sizeof(double));
        assert_memory_equal(&a[i].force_N, &b[i].force_N, sizeof(double));
        assert_memory_equal(&a[i].force_stress_N, &b[i].force_stress_N, sizeof(double));
        wb = fmax(wb, fabs(a[i].Kf_N_per_A / ref[i].Kf_N_per_A - 1));
        wl = fmax(wl, fabs(a[i].L_H / ref[i].L_H - 1));
        wf = fmax(wf, fabs(a[i].force_N / ref[i].force_N - 1));
    }
    printf("# round sliding against re-meshed: Bl %.3f %%, Le %.3f %%, force %.3f %% at worst\n",
           100 * wb, 100 * wl, 100 * wf);
    assert_true(wb < 2.5e-3 && wf < 2.5e-3 && wl < 5e-3);
    vc_design fine = df->d;
    fine.fem.size_scale = 0.5;
    const int at[3] = {6, 20, 34};
    double xf[3], es = 0.0, er = 0.0, bs[N], br[N];
    vc_fem_round_out fo[3];
    for (int k = 0; k < 3; k++)
        xf[k] = x[at[k]];
    assert_int_equal(vc_fem_round_stroke(&fine, xf, 3, 1, 0.0, 2, fo, &err), VC_OK);
    for (int k = 0; k < 3; k++) {
        es = fmax(es, fabs(a[at[k]].Kf_N_per_A / fo[k].Kf_N_per_A - 1));
        er = fmax(er, fabs(ref[at[k]].Kf_N_per_A / fo[k].Kf_N_per_A - 1));
    }
    for (int i = 0; i < N; i++) {
        bs[i] = a[i].Kf_N_per_A;
        br[i] = ref[i].Kf_N_per_A;
    }
    double d5s = max_diff(bs, N, 5) / br[N / 2], d5r = max_diff(br, N, 5) / br[N / 2];
    printf("# round against a fine mesh (%d triangles): sliding Bl %.3f %%, re-meshed %.3f %% at "
           "worst; Bl fifth difference %.2e sliding, %.2e re-meshed of Bl(0)\n",
           fo[1].triangles, 100 * es, 100 * er, d5s, d5r);
    assert_true(es < 1e-3 && es < er);
    assert_true(d5s < 0.5 * d5r);
    o.remesh = 1;
    assert_int_equal(vc_fem_round_stroke_solve(&df->d, x, 3, 1, 0.0, &o, b, &info, &err), VC_OK);
    assert_int_equal(info.sliding, 0);
    assert_memory_equal(&b[2].Kf_N_per_A, &ref[2].Kf_N_per_A, sizeof(double));
    const double bad[2] = {1e-3, 0.0};
    assert_int_equal(vc_fem_round_stroke_solve(&df->d, bad, 2, 1, 0.0, &o, b, &info, &err),
                     VC_ERR_INPUT);
    free(a);
    vc_design_free(&df);
}

/* A round design's sweep (fem_axi_stroke.c): its positions on 1 and 2 threads give the
 * same bits, each that of the position solved alone. */
static void test_round_jobs(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/round_vca.ini", NULL, 0, &df, &err), VC_OK);
    const double x[3] = {-2e-3, 0.0, 3e-3};
    vc_fem_round_out a[3], b[3], one;
    assert_int_equal(vc_fem_round_stroke(&df->d, x, 3, 1, 0.0, 1, a, &err), VC_OK);
    assert_int_equal(vc_fem_round_stroke(&df->d, x, 3, 1, 0.0, 2, b, &err), VC_OK);
    assert_int_equal(vc_fem_round_solve(&df->d, x[2], 1, 0.0, &one, &err), VC_OK);
    for (int i = 0; i < 3; i++) {
        assert_memory_equal(&a[i].Kf_N_per_A, &b[i].Kf_N_per_A, sizeof(double));
        assert_memory_equal(&a[i].L_H, &b[i].L_H, sizeof(double));
        assert_memory_equal(&a[i].force_stress_N, &b[i].force_stress_N, sizeof(double));
    }
    assert_memory_equal(&one.force_N, &b[2].force_N, sizeof(double));
    assert_int_equal(vc_fem_round_stroke(&df->d, x, 3, 1, 0.0, -1, a, &err), VC_ERR_INPUT);
    vc_design_free(&df);
}

/* Independent solves on threads (a design-key sweep): 1 and 2 jobs give the same bits,
 * each that of the solve alone; a bad input reports its index. */
static void test_solve_many(void **state)
{
    (void)state;
    vc_fem_actuator_in in[3];
    char iron[600];
    design_in(&in[0], iron, sizeof iron);
    in[0].mesh.size_scale = 2.0;
    in[1] = in[2] = in[0];
    in[1].geom.iron_thickness = 6e-3;
    in[2].geom.iron_thickness = 3e-3;
    vc_fem_actuator_out a[3], b[3], one;
    vc_error err;
    int failed;
    assert_int_equal(vc_fem_actuator_solve_many(in, 3, 1, a, &failed, &err), VC_OK);
    assert_int_equal(vc_fem_actuator_solve_many(in, 3, 2, b, &failed, &err), VC_OK);
    assert_int_equal(vc_fem_actuator_solve(&in[2], &one, NULL, NULL, NULL, &err), VC_OK);
    for (int i = 0; i < 3; i++) {
        assert_memory_equal(&a[i].Kf_N_per_A, &b[i].Kf_N_per_A, sizeof(double));
        assert_memory_equal(&a[i].L_H, &b[i].L_H, sizeof(double));
    }
    assert_memory_equal(&one.B_wall_mid_T, &b[2].B_wall_mid_T, sizeof(double));
    assert_true(b[2].B_wall_mid_T > b[0].B_wall_mid_T); /* thinner wall, more loaded */
    in[1].turns = -1.0;
    assert_int_equal(vc_fem_actuator_solve_many(in, 3, 2, b, &failed, &err), VC_ERR_INPUT);
    assert_int_equal(failed, 1);
}

/* Positions not increasing, none, or a negative number of jobs: VC_ERR_INPUT. */
static void test_sweep_bad_input(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    char iron[600];
    design_in(&in, iron, sizeof iron);
    vc_fem_stroke_opts o;
    vc_fem_stroke_opts_default(&o);
    vc_fem_actuator_out out[3];
    vc_fem_stroke_info info;
    vc_error err;
    const double bad[3] = {0.0, 1e-3, 1e-3}, ok[3] = {0.0, 1e-3, 2e-3};
    assert_int_equal(vc_fem_stroke_solve(&in, bad, 3, &o, out, &info, &err), VC_ERR_INPUT);
    assert_int_equal(vc_fem_stroke_solve(&in, ok, 0, &o, out, &info, &err), VC_ERR_INPUT);
    o.jobs = -1;
    assert_int_equal(vc_fem_stroke_solve(&in, ok, 3, &o, out, &info, &err), VC_ERR_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slide_mesh),
        cmocka_unit_test(test_slide_locator),
        cmocka_unit_test(test_sweep_agrees_smooth),
        cmocka_unit_test(test_sweep_third_difference_scaling),
        cmocka_unit_test(test_sweep_jobs),
        cmocka_unit_test(test_sweep_bad_input),
        cmocka_unit_test(test_round_jobs),
        cmocka_unit_test(test_round_slide_mesh),
        cmocka_unit_test(test_round_sliding),
        cmocka_unit_test(test_solve_many),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
