/* test_fem.c - magnetostatic solver validation against known answers.
 *
 * Every case has an analytic or structural answer that a wrong formula (sign of
 * a source, missing Jacobian term, wrong boundary operator, wrong force
 * expression) would miss by far more than the stated tolerance. Meshes are
 * built by hand (tests/support/fem_testmesh.c) so that the symmetric models
 * share their triangles exactly. Figures are printed as TAP comments. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"
#include "tests/support/fem_testmesh.h"

#define MU0 VC_FEM_MU0
#define MM 1e-3

static vc_region reg(const char *name, vc_region_kind kind, double mx, int cs)
{
    vc_region r;
    memset(&r, 0, sizeof r);
    snprintf(r.name, sizeof r.name, "%s", name);
    r.kind = kind;
    r.mag_dir[0] = mx;
    r.current_sign = cs;
    return r;
}

static vc_fem_region_props linear(double mu_r, double J)
{
    vc_fem_region_props p;
    memset(&p, 0, sizeof p);
    p.material = VC_FEM_MAT_LINEAR;
    p.mu_r = mu_r;
    p.J_A_per_m2 = J;
    return p;
}

static vc_fem_region_props magnet(double mu_r, double Brx, double Bry)
{
    vc_fem_region_props p = linear(mu_r, 0.0);
    p.material = VC_FEM_MAT_MAGNET;
    p.Br_T[0] = Brx;
    p.Br_T[1] = Bry;
    return p;
}

static void solve_ok(vc_fem *f, vc_fem_linear lin, vc_fem_solve_info *info)
{
    vc_fem_solve_opts o;
    vc_fem_solve_opts_default(&o);
    o.linear = lin;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_fem_solve(f, &o, info, NULL, NULL, &err);
    if (st != VC_OK)
        fail_msg("solve: %s", err.msg);
    assert_true(info->residual <= 1e-10);
}

/* ------------------------------------------------------------ disc problems */

typedef struct {
    double cx[2], cy[2], a; /* circles (up to 2) */
    int n;
} circles;

static int in_circles(double x, double y, void *user)
{
    const circles *c = user;
    for (int k = 0; k < c->n; k++)
        if (hypot(x - c->cx[k], y - c->cy[k]) < c->a)
            return k + 1;
    return 0;
}

/* Two long parallel conductors, opposite currents I, distance d: the force per
 * metre is mu0 I^2 / (2 pi d), repulsive (Jackson 5.12 with the field of a line
 * current). Disc R = 2 d with the open boundary: the DtN map is exact, so the
 * remaining error is the conductors' staircase shape (elements whose centroid
 * lies within a = 1.2 mm, h = 0.22 mm; total current exact): measured 1.4 %,
 * 0.8 %, 0.3 % with 60, 90, 120 rings, not monotone as the shape changes:
 * 1.5 % at 90 rings. The same disc with A = 0 on r = 2 d misses by the image
 * currents (24 %) and must be far worse. Lorentz and Maxwell stress must agree
 * within 1 %. The line's inductance must match within 1 % (it depends on the
 * conductors' shape only through a logarithm). */
static void test_parallel_conductors(void **state)
{
    (void)state;
    double d = 10 * MM, I = 100.0;
    circles c = {{-0.5 * d, 0.5 * d}, {0, 0}, 1.2 * MM, 2};
    vc_region rg[3] = {reg("air", VC_REGION_AIR, 0, 0), reg("c1", VC_REGION_COIL, 0, 1),
                       reg("c2", VC_REGION_COIL, 0, -1)};
    vc_mesh *m = vc_test_mesh_disc(2 * d, 90, rg, 3, in_circles, &c);
    assert_non_null(m);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    double area[3] = {0, 0, 0};
    for (int e = 0; e < m->n_tri; e++)
        area[m->tri_region[e]] += f->area[e];
    assert_int_equal(vc_fem_set_region(f, 1, &(vc_fem_region_props){.material = VC_FEM_MAT_LINEAR,
                                                                     .mu_r = 1, .J_A_per_m2 = I / area[1]},
                                       &err), VC_OK);
    assert_int_equal(vc_fem_set_region(f, 2, &(vc_fem_region_props){.material = VC_FEM_MAT_LINEAR,
                                                                     .mu_r = 1, .J_A_per_m2 = -I / area[2]},
                                       &err), VC_OK);
    double F_exact = MU0 * I * I / (2 * M_PI * d);
    double errs[2];
    for (int pass = 0; pass < 2; pass++) {
        assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, pass ? VC_FEM_BC_DIRICHLET : VC_FEM_BC_OPEN, &err),
                         VC_OK);
        vc_fem_solve_info info;
        solve_ok(f, VC_FEM_LIN_REFACTOR, &info);
        int body[3] = {0, 1, 0};
        double F[2], Fs[2];
        vc_fem_force_lorentz(f, body, NULL, F);
        vc_status st = vc_fem_force_stress(f, body, 2.0 * MM, NULL, Fs, &err);
        if (st != VC_OK)
            fail_msg("stress: %s", err.msg);
        /* conductor 1 at x = -d/2 is pushed away from conductor 2: -x */
        errs[pass] = fabs(-F[0] - F_exact) / F_exact;
        printf("# conductors (%s): F %.6g N/m (Lorentz), %.6g N/m (stress), exact %.6g, "
               "error %.3f %%, Fy %.2g\n", pass ? "A = 0 at R = 2d" : "open", -F[0], -Fs[0],
               F_exact, 100 * errs[pass], F[1]);
        assert_true(fabs(F[0] - Fs[0]) < 0.01 * F_exact);
        assert_true(fabs(F[1]) < 1e-3 * F_exact);
        if (pass == 0) {
            /* the go-and-return line: L = (mu0 / pi) (ln(d / a) + 1/4) per metre for
             * round wires (Hammond, Electromagnetism for Engineers, sec. 6.5), a the
             * radius of a circle of the conductors' meshed area; flux linkage
             * (1/I^2) int J A against energy 2 W / I^2 (with the exterior's share) */
            double psi = (I / area[1]) * vc_fem_region_integral_A(f, 1) -
                         (I / area[2]) * vc_fem_region_integral_A(f, 2);
            double L = psi / (I * I), Lw = 2 * vc_fem_energy(f) / (I * I);
            double ae = sqrt(area[1] / M_PI);
            double Lx = MU0 / M_PI * (log(d / ae) + 0.25);
            printf("# go-and-return line: L %.6g H/m (flux), %.6g H/m (energy), exact %.6g H/m "
                   "(%.3f %%)\n", L, Lw, Lx, 100 * (L / Lx - 1));
            assert_true(fabs(L / Lx - 1) < 0.01);
            assert_true(fabs(Lw / L - 1) < 1e-9);
        }
    }
    assert_true(errs[0] < 0.015);
    assert_true(errs[0] < 0.2 * errs[1]);
    vc_fem_free(&f);
    vc_test_mesh_free(&m);
}

/* A long cylinder magnetised across its axis, B = mu0 mu_rec H + Br, in free
 * space: the inside field is uniform, B = Br / (mu_rec + 1) (2-D demagnetising
 * factor 1/2). Cylinder radius R/3 inside a disc with the open boundary; the
 * cylinder is the 120-gon of ring K/3, whose shape error is 0.05 %: 0.5 %. */
static void test_magnet_cylinder(void **state)
{
    (void)state;
    double R = 15 * MM, a = 5 * MM, Br = 1.2, mu = 1.05;
    circles c = {{0, 0}, {0, 0}, a, 1};
    vc_region rg[2] = {reg("air", VC_REGION_AIR, 0, 0), reg("magnet", VC_REGION_MAGNET, 1, 0)};
    vc_mesh *m = vc_test_mesh_disc(R, 60, rg, 2, in_circles, &c);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    assert_int_equal(vc_fem_set_region(f, 1, &(vc_fem_region_props){.material = VC_FEM_MAT_MAGNET,
                                                                     .mu_r = mu, .Br_T = {Br, 0}},
                                       &err), VC_OK);
    assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, &err), VC_OK);
    vc_fem_solve_info info;
    solve_ok(f, VC_FEM_LIN_PCG, &info);
    double B[2];
    vc_fem_region_mean_B(f, 1, B, NULL);
    double want = Br / (mu + 1);
    printf("# magnet cylinder: <Bx> %.6f T, By %.2g, exact %.6f T (%.3f %%)\n", B[0], B[1], want,
           100 * (B[0] / want - 1));
    assert_true(fabs(B[0] / want - 1) < 0.005);
    assert_true(fabs(B[1]) < 1e-3 * want);
    vc_fem_free(&f);
    vc_test_mesh_free(&m);
}

/* A permeable cylinder (mu_r = 100) in a uniform applied field B0: inside
 * B = 2 mu_r / (mu_r + 1) B0. Solved for the reaction field A' = A - B0 y,
 * which decays: curl(nu curl A') = -curl((nu - nu0) B0) is a magnet-like source
 * in the cylinder with mu_rec = mu_r and Br = (mu_r - 1) B0 (Binns et al.,
 * ch. 4, equivalent magnetisation). Open boundary at 3 a: 0.5 %; A = 0 at 3 a
 * (a box far too small) misses by several per cent and must be worse. */
static void test_permeable_cylinder(void **state)
{
    (void)state;
    double R = 15 * MM, a = 5 * MM, B0 = 0.5, mu = 100;
    circles c = {{0, 0}, {0, 0}, a, 1};
    vc_region rg[2] = {reg("air", VC_REGION_AIR, 0, 0), reg("iron", VC_REGION_IRON, 0, 0)};
    vc_mesh *m = vc_test_mesh_disc(R, 60, rg, 2, in_circles, &c);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    assert_int_equal(vc_fem_set_region(f, 1, &(vc_fem_region_props){.material = VC_FEM_MAT_MAGNET,
                                                                     .mu_r = mu, .Br_T = {(mu - 1) * B0, 0}},
                                       &err), VC_OK);
    double want = 2 * mu / (mu + 1) * B0, e[2];
    for (int pass = 0; pass < 2; pass++) {
        assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, pass ? VC_FEM_BC_DIRICHLET : VC_FEM_BC_OPEN, &err),
                         VC_OK);
        vc_fem_solve_info info;
        solve_ok(f, VC_FEM_LIN_REFACTOR, &info);
        double B[2];
        vc_fem_region_mean_B(f, 1, B, NULL);
        double Bin = B0 + B[0];
        e[pass] = fabs(Bin / want - 1);
        printf("# permeable cylinder (%s): B inside %.6f T, exact %.6f T (%.3f %%)\n",
               pass ? "A' = 0 at 3a" : "open", Bin, want, 100 * (Bin / want - 1));
    }
    assert_true(e[0] < 0.005);
    assert_true(e[1] > 5 * e[0]);
    vc_fem_free(&f);
    vc_test_mesh_free(&m);
}

/* ------------------------------------------------ the actuator on a grid
 * Millimetres: coil |x| < 1, 2 < |y| < 20; magnets 2 < |x| < 6, 1 < |y| < ym1
 * (magnetised +x above y = 0, -x below, so e = 4, D = 4); iron 6 < |x| < xi1,
 * |y| < yi; a box of half-size 40 with A = 0. */
typedef struct {
    vc_symmetry sym;
    double ym1, xi1, yi;
} grid_act;

enum { R_AIR, R_COIL_UP, R_COIL_LO, R_MAG_UR, R_MAG_LR, R_MAG_UL, R_MAG_LL, R_IRON_R, R_IRON_L, R_N };

static int act_region(double x, double y, void *user)
{
    const grid_act *g = user;
    double ax = fabs(x) / MM, ay = fabs(y) / MM;
    int right = x > 0, up = y > 0;
    if (ax < 1 && ay > 2 && ay < 20)
        return up ? R_COIL_UP : R_COIL_LO;
    if (ax > 2 && ax < 6 && ay > 1 && ay < g->ym1)
        return right ? (up ? R_MAG_UR : R_MAG_LR) : (up ? R_MAG_UL : R_MAG_LL);
    if (ax > 6 && ax < g->xi1 && ay < g->yi)
        return right ? R_IRON_R : R_IRON_L;
    return R_AIR;
}

static vc_mesh *act_mesh(const grid_act *g, double h_mm)
{
    vc_region rg[R_N] = {reg("air", VC_REGION_AIR, 0, 0),
                         reg("coil_upper", VC_REGION_COIL, 0, 1),
                         reg("coil_lower", VC_REGION_COIL, 0, -1),
                         reg("magnet_upper_right", VC_REGION_MAGNET, 1, 0),
                         reg("magnet_lower_right", VC_REGION_MAGNET, -1, 0),
                         reg("magnet_upper_left", VC_REGION_MAGNET, 1, 0),
                         reg("magnet_lower_left", VC_REGION_MAGNET, -1, 0),
                         reg("iron_right", VC_REGION_IRON, 0, 0),
                         reg("iron_left", VC_REGION_IRON, 0, 0)};
    int n = (int)lround(40.0 / h_mm);
    double x0 = g->sym == VC_SYM_FULL ? -40 * MM : 0.0, y0 = g->sym == VC_SYM_QUARTER ? 0.0 : -40 * MM;
    int nx = g->sym == VC_SYM_FULL ? 2 * n : n, ny = g->sym == VC_SYM_QUARTER ? n : 2 * n;
    double *xs = malloc((size_t)(nx + 1) * sizeof *xs), *ys = malloc((size_t)(ny + 1) * sizeof *ys);
    vc_test_linspace(xs, x0, 40 * MM, nx + 1);
    vc_test_linspace(ys, y0, 40 * MM, ny + 1);
    int tag[4] = {g->sym == VC_SYM_QUARTER ? VC_BND_SYM_Y : VC_BND_FAR, VC_BND_FAR, VC_BND_FAR,
                  g->sym == VC_SYM_FULL ? VC_BND_FAR : VC_BND_SYM_X};
    vc_mesh *m = vc_test_mesh_grid(xs, nx + 1, ys, ny + 1, tag, rg, R_N, act_region, (void *)g);
    free(xs);
    free(ys);
    return m;
}

/* Materials: magnets Br along +-x, iron linear mu_r (bh == NULL) or a curve,
 * coil current density J (upper +J, lower -J). */
static void act_props(vc_fem *f, double Br, double mu_rec, double mu_iron, const vc_fem_bh *bh,
                      double J)
{
    vc_error err;
    for (int r = 0; r < R_N; r++) {
        vc_fem_region_props p = linear(1, 0);
        if (r >= R_MAG_UR && r <= R_MAG_LL) {
            double s = (r == R_MAG_UR || r == R_MAG_UL) ? 1 : -1;
            p = magnet(mu_rec, s * Br, 0);
        } else if (r == R_IRON_R || r == R_IRON_L) {
            p = linear(mu_iron, 0);
            if (bh) {
                p.material = VC_FEM_MAT_BH;
                p.bh = bh;
            }
        } else if (r == R_COIL_UP) {
            p.J_A_per_m2 = J;
        } else if (r == R_COIL_LO) {
            p.J_A_per_m2 = -J;
        }
        assert_int_equal(vc_fem_set_region(f, r, &p, &err), VC_OK);
    }
}

static vc_fem_bh *steel(void)
{
    static const double H[] = {0,       238.7,   318.3,   477.5,   636.6,    795.8,
                               1114.1,  1591.5,  2387.3,  3978.9,  7957.7,   15915.5,
                               23873.2, 39788.7, 79577.5, 159155.0, 318310.0};
    static const double B[] = {0,     0.2503, 0.35,  0.552, 0.726, 0.854, 1.029, 1.185, 1.315,
                               1.461, 1.635,  1.78,  1.87,  1.985, 2.102, 2.222, 2.43};
    vc_fem_bh *c = NULL;
    vc_error err;
    assert_int_equal(vc_fem_bh_new(H, B, 17, "1010", &c, &err), VC_OK);
    return c;
}

/* The grid actuator g = {sym, 21, 8, 25} meshed at h_mm with its FEM: saturating
 * steel iron, magnets of 1.3 T (mu_rec 1.05), coil current density J. The iron
 * tests' common set-up; steel_act_close frees it. */
typedef struct {
    vc_fem_bh *bh;
    vc_mesh *m;
    vc_fem *f;
} steel_act;

static void steel_act_open(steel_act *a, vc_symmetry sym, double h_mm, double J)
{
    a->bh = steel();
    grid_act g = {sym, 21, 8, 25};
    a->m = act_mesh(&g, h_mm);
    a->f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(a->m, &a->f, &err), VC_OK);
    act_props(a->f, 1.3, 1.05, 0, a->bh, J);
}

static void steel_act_close(steel_act *a)
{
    vc_fem_free(&a->f);
    vc_test_mesh_free(&a->m);
    vc_fem_bh_free(&a->bh);
}

static double gap_mean(const vc_fem *f)
{
    double B[2];
    vc_fem_region_mean_B(f, R_COIL_UP, B, NULL);
    return B[0];
}

/* Quarter, half and full models of the same magnets-only problem with
 * saturating iron, on meshes that coincide triangle for triangle: the gap field
 * must agree to the solver tolerance (1e-8 relative for rtol 1e-10). A wrong
 * symmetry condition (A = 0 on y = 0 for the magnets) changes it by tens of per
 * cent. */
static void test_symmetry_models_agree(void **state)
{
    (void)state;
    vc_fem_bh *bh = steel();
    double Bg[3];
    for (int s = 0; s < 3; s++) {
        grid_act g = {(vc_symmetry)s, 21, 8, 25};
        vc_mesh *m = act_mesh(&g, 0.5);
        vc_fem *f = NULL;
        vc_error err;
        assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
        act_props(f, 1.3, 1.05, 0, bh, 0);
        vc_fem_solve_info info;
        solve_ok(f, VC_FEM_LIN_PCG, &info);
        Bg[s] = gap_mean(f);
        printf("# %s model: %d triangles, %d Newton steps, <Bx> coil %.10f T\n",
               vc_symmetry_str((vc_symmetry)s), m->n_tri, info.newton_iterations, Bg[s]);
        if (s == 0) {
            /* the wrong condition on y = 0 for the magnets' field */
            assert_int_equal(vc_fem_set_bc(f, VC_BND_SYM_Y, VC_FEM_BC_DIRICHLET, &err), VC_OK);
            solve_ok(f, VC_FEM_LIN_PCG, &info);
            assert_true(fabs(gap_mean(f) - Bg[0]) > 0.05 * Bg[0]);
        }
        vc_fem_free(&f);
        vc_test_mesh_free(&m);
    }
    assert_true(fabs(Bg[1] - Bg[0]) < 1e-8 * Bg[0]);
    assert_true(fabs(Bg[2] - Bg[0]) < 1e-8 * Bg[0]);
    vc_fem_bh_free(&bh);
}

/* The magnets' own flux linkage with the coil vanishes by symmetry: their A is
 * even in y and the bundles' current odd, so int A over the upper bundle equals
 * int A over the lower one. The grid's alternating diagonals make the half
 * model's mesh exactly mirror-symmetric in y, so the two integrals must agree
 * to rounding (1e-9 of either) with saturating iron; the coil's own field,
 * odd in y, must give integrals of opposite sign and equal size. (On a CGAL
 * mesh the magnets' linkage is small but not zero: the actuator subtracts it,
 * fem_actuator.c step 6.) */
static void test_magnet_linkage_symmetric(void **state)
{
    (void)state;
    steel_act a;
    steel_act_open(&a, VC_SYM_HALF, 0.5, 0);
    vc_fem *f = a.f;
    vc_fem_solve_info info;
    solve_ok(f, VC_FEM_LIN_PCG, &info);
    double up = vc_fem_region_integral_A(f, R_COIL_UP), lo = vc_fem_region_integral_A(f, R_COIL_LO);
    printf("# magnets' linkage, symmetric half mesh: int A upper %.12g, lower %.12g Wb m\n", up, lo);
    assert_true(fabs(up) > 1e-12);
    assert_true(fabs(up - lo) < 1e-9 * fabs(up));
    act_props(f, 0.0, 1.05, 0, a.bh, 1e6);
    solve_ok(f, VC_FEM_LIN_PCG, &info);
    up = vc_fem_region_integral_A(f, R_COIL_UP);
    lo = vc_fem_region_integral_A(f, R_COIL_LO);
    assert_true(fabs(up + lo) < 1e-9 * fabs(up));
    steel_act_close(&a);
}

/* The 1-D magnetic circuit: two magnets of thickness D in series with the gap
 * e and ideal iron give B = Br / (1 + mu_rec e / (2 D)) (docs/architecture.md; the
 * paper's eq. (6) prints e/D). Iron mu_r = 1e5 (near ideal). Fringing and
 * leakage around the magnet ends lower the FEM's mid-gap field by a fraction
 * that falls as the magnets get taller (e / height): measured 0.54 % for 20 mm
 * magnets and 0.03 % for 35 mm; required under 1 % and 0.2 %, and shrinking.
 * The e/D variant is 26 % lower and must be rejected. */
static void test_magnetic_circuit(void **state)
{
    (void)state;
    double Br = 1.3, mu = 1.05, e = 4, D = 4;
    double want = Br / (1 + mu * e / (2 * D)), dev[2];
    const double heights[2] = {21, 36};
    for (int k = 0; k < 2; k++) {
        grid_act g = {VC_SYM_QUARTER, heights[k], 10, heights[k] + 3};
        vc_mesh *m = act_mesh(&g, 0.5);
        vc_fem *f = NULL;
        vc_error err;
        assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
        act_props(f, Br, mu, 1e5, NULL, 0);
        vc_fem_solve_info info;
        solve_ok(f, VC_FEM_LIN_PCG, &info);
        double B[2];
        assert_int_equal(vc_fem_B_at(f, 0.25 * MM, 0.5 * (1 + heights[k]) * MM, B, &err), VC_OK);
        dev[k] = 1 - B[0] / want;
        printf("# 1-D circuit, magnets %g mm tall: B mid-gap %.5f T, 1-D %.5f T, "
               "fringing/leakage loss %.2f %% (e/D form: %.5f T)\n",
               heights[k] - 1, B[0], want, 100 * dev[k], Br / (1 + mu * e / D));
        assert_true(fabs(B[0] - Br / (1 + mu * e / D)) > 0.05 * want);
        vc_fem_free(&f);
        vc_test_mesh_free(&m);
    }
    assert_true(dev[0] > 0 && dev[0] < 0.01);
    assert_true(dev[1] > 0 && dev[1] < 0.002);
    assert_true(dev[1] < dev[0]);
}

/* Mesh convergence of the mean bundle field (h = 1, 0.5, 0.25 mm, linear iron
 * mu_r 1000): the observed order p = log2(|q1 - q2| / |q2 - q3|) must be at
 * least 1 (P1 elements give 2 for smooth fields; re-entrant corners of the
 * iron and magnets lower it) and the differences must shrink. */
static void test_mesh_convergence(void **state)
{
    (void)state;
    double q[3];
    const double hs[3] = {1.0, 0.5, 0.25};
    for (int k = 0; k < 3; k++) {
        grid_act g = {VC_SYM_QUARTER, 21, 10, 25};
        vc_mesh *m = act_mesh(&g, hs[k]);
        vc_fem *f = NULL;
        vc_error err;
        assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
        act_props(f, 1.3, 1.05, 1000, NULL, 0);
        vc_fem_solve_info info;
        solve_ok(f, VC_FEM_LIN_PCG, &info);
        q[k] = gap_mean(f);
        vc_fem_free(&f);
        vc_test_mesh_free(&m);
    }
    double p = log2(fabs(q[0] - q[1]) / fabs(q[1] - q[2]));
    printf("# mesh convergence: <Bx> %.7f, %.7f, %.7f T at h = 1, 0.5, 0.25 mm: observed order "
           "%.2f, extrapolated %.7f T\n", q[0], q[1], q[2], p,
           q[2] + (q[2] - q[1]) / (pow(2, p) - 1));
    assert_true(p >= 1.0);
    assert_true(fabs(q[1] - q[2]) < fabs(q[0] - q[1]));
}

/* The saturated case: 2 mm of 1010 behind the magnets (B well above 2 T).
 * Newton with exact solves must converge quadratically once close:
 * res_k+1 <= C res_k^2 with C = 1e3 for every step that starts below 1e-3 (a
 * Jacobian without the d nu / d B^2 term converges linearly, res_k+1 ~ 0.3
 * res_k, and fails this). The Jacobian must match central differences of the
 * residual (relative 1e-6 in the 2-norm; step 1e-6 of |A|: truncation ~1e-12,
 * rounding ~1e-10 relative). */
static void test_newton_quadratic_and_jacobian(void **state)
{
    (void)state;
    steel_act sa;
    steel_act_open(&sa, VC_SYM_QUARTER, 0.5, 0);
    vc_fem *f = sa.f;
    const vc_mesh *m = sa.m;
    vc_error err;
    vc_fem_solve_info info;
    solve_ok(f, VC_FEM_LIN_REFACTOR, &info);
    double peak, xy[2];
    assert_int_equal(vc_fem_region_peak_B(f, R_IRON_R, 0.0, &peak, xy, &err), VC_OK);
    printf("# saturated case: peak |B| in iron %.3f T at (%.2f, %.2f) mm; residuals:", peak,
           xy[0] / MM, xy[1] / MM);
    for (int k = 0; k <= info.newton_iterations; k++)
        printf(" %.1e", info.residual_history[k]);
    printf("\n");
    assert_true(peak > 2.0);
    int checked = 0;
    for (int k = 0; k < info.newton_iterations; k++) {
        double a = info.residual_history[k], b = info.residual_history[k + 1];
        if (a < 1e-3 && b > 1e-13) {
            assert_true(b <= 1e3 * a * a);
            checked++;
        }
    }
    assert_true(checked >= 1);
    /* Jacobian against finite differences at a saturated, unconverged state */
    int n = m->n_nodes;
    double *A = malloc((size_t)n * sizeof *A), *v = malloc((size_t)n * sizeof *v);
    double *rp = malloc((size_t)n * sizeof *rp), *rm = malloc((size_t)n * sizeof *rm);
    double *Jv = malloc((size_t)n * sizeof *Jv);
    const double *As = vc_fem_potential(f);
    double amax = 0;
    uint32_t seed = 12345;
    for (int i = 0; i < n; i++) {
        seed = seed * 1664525u + 1013904223u;
        v[i] = f->fixed[i] ? 0.0 : ((double)(seed >> 8) / 16777216.0 - 0.5);
        A[i] = 0.9 * As[i];
        amax = fmax(amax, fabs(As[i]));
    }
    double h = 1e-6 * amax;
    for (int i = 0; i < n; i++)
        A[i] += h * v[i];
    assert_int_equal(vc_fem_eval(f, A, rp, 0, &err), VC_OK);
    for (int i = 0; i < n; i++)
        A[i] -= 2 * h * v[i];
    assert_int_equal(vc_fem_eval(f, A, rm, 0, &err), VC_OK);
    for (int i = 0; i < n; i++)
        A[i] += h * v[i];
    assert_int_equal(vc_fem_eval(f, A, Jv, 1, &err), VC_OK); /* Jacobian at A */
    vc_fem_sparse_matvec(f->sp, v, Jv);
    double num = 0, den = 0;
    for (int i = 0; i < n; i++) {
        if (f->fixed[i])
            continue;
        double fd = (rp[i] - rm[i]) / (2 * h);
        num += (fd - Jv[i]) * (fd - Jv[i]);
        den += Jv[i] * Jv[i];
    }
    printf("# Jacobian vs central differences: relative difference %.2e\n", sqrt(num / den));
    assert_true(sqrt(num / den) < 1e-6);
    free(A);
    free(v);
    free(rp);
    free(rm);
    free(Jv);
    steel_act_close(&sa);
}

/* Half model, magnets and coil current together, saturating iron: Lorentz
 * force on both bundles against the weighted Maxwell stress over a 0.5 mm air
 * shell: within 1 % (both converge at O(h); their difference measures the
 * discretisation). The Lorentz force must also match N I l (<Bx>_up -
 * <Bx>_lo) per metre exactly (same field, same quadrature). */
static void test_lorentz_vs_stress(void **state)
{
    (void)state;
    double S = 2 * MM * 18 * MM, NI = 200 * 2.0, J = NI / S;
    steel_act a;
    steel_act_open(&a, VC_SYM_HALF, 0.25, J);
    vc_fem *f = a.f;
    vc_error err;
    vc_fem_solve_info info;
    solve_ok(f, VC_FEM_LIN_PCG, &info);
    int body[R_N] = {0};
    body[R_COIL_UP] = body[R_COIL_LO] = 1;
    double F[2], Fs[2], Bu[2], Bl[2];
    vc_fem_force_lorentz(f, body, NULL, F);
    assert_int_equal(vc_fem_force_stress(f, body, 0.5 * MM, NULL, Fs, &err), VC_OK);
    vc_fem_region_mean_B(f, R_COIL_UP, Bu, NULL);
    vc_fem_region_mean_B(f, R_COIL_LO, Bl, NULL);
    double Fb = 0.5 * NI * (Bu[0] - Bl[0]); /* the half model holds half of each bundle */
    printf("# coil force (half model, NI = %g A): Lorentz %.5f N/m, stress %.5f N/m "
           "(%.3f %%), N I <Bx> form %.5f N/m\n", NI, 2 * F[1], 2 * Fs[1],
           100 * (Fs[1] / F[1] - 1), 2 * Fb);
    assert_true(F[1] > 0);
    assert_true(fabs(Fs[1] / F[1] - 1) < 0.01);
    assert_true(fabs(Fb / F[1] - 1) < 1e-9);
    /* a shell reaching the magnets is refused */
    assert_int_equal(vc_fem_force_stress(f, body, 1.5 * MM, NULL, Fs, &err), VC_ERR_INPUT);
    steel_act_close(&a);
}

/* Iteration cap and error paths: a capped Newton returns VC_ERR_NUMERIC with
 * the residual; bad inputs are refused. */
static void test_error_paths(void **state)
{
    (void)state;
    steel_act a;
    steel_act_open(&a, VC_SYM_QUARTER, 1.0, 0);
    vc_fem *f = a.f;
    vc_error err;
    vc_fem_solve_opts o;
    vc_fem_solve_opts_default(&o);
    o.max_newton = 2;
    vc_fem_solve_info info;
    assert_int_equal(vc_fem_solve(f, &o, &info, NULL, NULL, &err), VC_ERR_NUMERIC);
    assert_int_equal(info.end, VC_FEM_END_MAX_ITER);
    assert_non_null(strstr(err.msg, "residual"));
    vc_fem_region_props p = linear(1, 0);
    p.material = VC_FEM_MAT_BH;
    assert_int_equal(vc_fem_set_region(f, 0, &p, &err), VC_ERR_INPUT);
    assert_int_equal(vc_fem_set_region(f, 99, &p, &err), VC_ERR_INPUT);
    assert_int_equal(vc_fem_set_bc(f, VC_BND_SYM_X, VC_FEM_BC_OPEN, &err), VC_ERR_INPUT);
    /* the open boundary on a box is refused at solve */
    assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, &err), VC_OK);
    assert_int_equal(vc_fem_solve(f, NULL, &info, NULL, NULL, &err), VC_ERR_INPUT);
    /* no sources: A = 0 */
    assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_DIRICHLET, &err), VC_OK);
    act_props(f, 0, 1.05, 0, a.bh, 0);
    assert_int_equal(vc_fem_solve(f, NULL, &info, NULL, NULL, &err), VC_OK);
    assert_int_equal(info.end, VC_FEM_END_ZERO);
    vc_fem_free(&a.f);
    vc_fem_free(&a.f); /* a second free of the cleared pointer is a no-op */
    steel_act_close(&a);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parallel_conductors),
        cmocka_unit_test(test_magnet_cylinder),
        cmocka_unit_test(test_permeable_cylinder),
        cmocka_unit_test(test_symmetry_models_agree),
        cmocka_unit_test(test_magnet_linkage_symmetric),
        cmocka_unit_test(test_magnetic_circuit),
        cmocka_unit_test(test_mesh_convergence),
        cmocka_unit_test(test_newton_quadratic_and_jacobian),
        cmocka_unit_test(test_lorentz_vs_stress),
        cmocka_unit_test(test_error_paths),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
