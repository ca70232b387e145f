/* test_round_fem.c - the axisymmetric solver (fem/fem_axi.c) against oracles.
 *
 * Every answer is analytic (Biot-Savart on the axis of a rectangular-section
 * coil, Nagaoka's elliptic-integral inductance of a current sheet, Wheeler's
 * formula, the uniformly magnetised sphere, a dipole's force on a ring) or a
 * structural identity (a uniform field solves the discrete equations exactly;
 * Lorentz and Maxwell stress agree; energy and flux give the same L). The
 * meshes come from the round geometry builder (mesh/geometry_round.c) through
 * CGAL. Figures are printed as TAP comments. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_sf_ellint.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

#define MU0 VC_FEM_MU0
#define MM 1e-3

static vc_axi_piece disc(const char *name, vc_region_kind kind, double h, double zc, double R)
{
    vc_axi_piece p = vc_axi_rect(name, kind, h, 0, 0, 0, 0);
    p.shape = VC_AXI_DISC;
    p.rect_m[1] = zc;
    p.rect_m[2] = R;
    return p;
}

static void box(vc_axi_geom *g, double far, double h_air, double h_far)
{
    g->r_far = far;
    g->z_far = far;
    g->h_air = h_air;
    g->h_far = h_far;
    g->grading = 0.3;
}

static vc_mesh *mesh_of(const vc_axi_geom *g, double scale)
{
    vc_pslg *p = NULL;
    vc_mesh *m = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_geom_axi_build(g, &p, &err) != VC_OK)
        fail_msg("geometry: %s", err.msg);
    vc_mesh_opts o;
    vc_mesh_opts_default(&o);
    o.size_scale = scale;
    if (vc_mesh_generate(p, &o, &m, &err) != VC_OK)
        fail_msg("mesh: %s", err.msg);
    vc_pslg_free(&p);
    assert_int_equal(m->axisymmetric, 1);
    return m;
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

static void solve_ok(vc_fem *f)
{
    vc_fem_solve_opts o;
    vc_fem_solve_opts_default(&o);
    vc_fem_solve_info info;
    vc_error err;
    vc_error_clear(&err);
    if (vc_fem_solve(f, &o, &info, NULL, NULL, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    assert_true(info.residual <= 1e-10);
}

/* A uniform axial field B0 is a = -B0 r / 2 (linear): it must satisfy the
 * discrete equations exactly at every free node of a source-free air box and
 * give B = (0, B0) in every element. Without the A/r term of B_z (planar
 * gradients on volume weights) the element field is B0 / 2 and the residual
 * is of the order of the element terms. */
static void test_uniform_field_exact(void **state)
{
    (void)state;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 20 * MM, 1 * MM, 3 * MM);
    g.n_pieces = 1;
    g.piece[0] = vc_axi_rect("iron", VC_REGION_AIR, 0.5 * MM, 0, -5 * MM, 4 * MM, 5 * MM);
    vc_mesh *m = mesh_of(&g, 1.0);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    assert_int_equal(vc_fem_axisymmetric(f), 1);
    /* the same relative permeability everywhere: a uniform field in any linear medium */
    vc_fem_region_props p = linear(7.0, 0.0);
    for (int r = 0; r < m->n_regions; r++)
        assert_int_equal(vc_fem_set_region(f, r, &p, &err), VC_OK);
    const double B0 = 1.3;
    double *A = malloc((size_t)m->n_nodes * sizeof *A), *r = malloc((size_t)m->n_nodes * sizeof *r);
    for (int i = 0; i < m->n_nodes; i++)
        A[i] = -0.5 * B0 * m->xy[2 * i];
    assert_int_equal(vc_fem_eval(f, A, r, 0, &err), VC_OK);
    double rmax = 0.0, term = 0.0, bdev = 0.0;
    for (int i = 0; i < m->n_nodes; i++)
        if (!f->fixed[i])
            rmax = fmax(rmax, fabs(r[i]));
    for (int e = 0; e < m->n_tri; e++) {
        double B[2];
        vc_fem_elem_B(f, A, e, B);
        bdev = fmax(bdev, hypot(B[0], B[1] - B0));
        term = fmax(term, f->area[e] * B0 / (7.0 * MU0) * fabs(f->gx[3 * e]));
    }
    printf("# uniform field: max |B - B0| %.3g T, max residual %.3g of element terms %.3g "
           "(%d triangles)\n",
           bdev, rmax, term, m->n_tri);
    assert_true(bdev < 1e-12 * B0);
    assert_true(rmax < 1e-10 * term);
    free(A);
    free(r);
    vc_fem_free(&f);
    vc_mesh_free(&m);
}

/* On-axis field of a coil of rectangular section a1..a2, z1..z2, uniform J
 * (the current loop integrated over the section; Jackson 5.40 with
 * int a^2 / (a^2 + u^2)^(3/2) da and then over z):
 *     B_z(z) = mu0 J / 2 [F(z2 - z) - F(z1 - z)],
 *     F(u) = u ln((a2 + sqrt(a2^2 + u^2)) / (a1 + sqrt(a1^2 + u^2))).
 * The current is along -phi (the planar +z), so the field points along -z. */
static double coil_axis_Bz(double J, double a1, double a2, double z1, double z2, double z)
{
    double u2 = z2 - z, u1 = z1 - z;
    double F2 = u2 * log((a2 + hypot(a2, u2)) / (a1 + hypot(a1, u2)));
    double F1 = u1 * log((a2 + hypot(a2, u1)) / (a1 + hypot(a1, u1)));
    return 0.5 * MU0 * J * (F2 - F1);
}

/* Mutual inductance of two coaxial filament loops (Maxwell; Smythe, Static and
 * Dynamic Electricity, 7.10 (1)): M = mu0 sqrt(r1 r2) [(2/k - k) K(k) - (2/k) E(k)],
 * k^2 = 4 r1 r2 / ((r1 + r2)^2 + (z1 - z2)^2). */
static double maxwell_M(double r1, double z1, double r2, double z2)
{
    double k = sqrt(4 * r1 * r2 / ((r1 + r2) * (r1 + r2) + (z1 - z2) * (z1 - z2)));
    double K = gsl_sf_ellint_Kcomp(k, GSL_PREC_DOUBLE), E = gsl_sf_ellint_Ecomp(k, GSL_PREC_DOUBLE);
    return MU0 * sqrt(r1 * r2) * ((2 / k - k) * K - 2 / k * E);
}

static void test_coil_axis_field(void **state)
{
    (void)state;
    const double a1 = 10 * MM, a2 = 12 * MM, z1 = -2 * MM, z2 = 2 * MM, J = 1e6;
    const double b1 = 6 * MM, b2 = 8 * MM, w1 = 5 * MM, w2 = 8 * MM; /* the pickup coil */
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 0.3, 1 * MM, 20 * MM);
    g.n_pieces = 3;
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, 0.25 * MM, a1, z1, a2, z2);
    g.piece[1] = vc_axi_rect("axis", VC_REGION_AIR, 0.2 * MM, 0, -12 * MM, 1 * MM, 12 * MM);
    g.piece[2] = vc_axi_rect("pickup", VC_REGION_COIL, 0.25 * MM, b1, w1, b2, w2);
    vc_mesh *m = mesh_of(&g, 0.5);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    vc_fem_region_props p = linear(1, J);
    assert_int_equal(vc_fem_set_region(f, 1, &p, &err), VC_OK);
    solve_ok(f);
    const double zs[] = {0, 5 * MM, 10 * MM};
    for (int k = 0; k < 3; k++) {
        double B[2];
        assert_int_equal(vc_fem_B_at(f, 1e-6, zs[k], B, &err), VC_OK);
        double want = -coil_axis_Bz(J, a1, a2, z1, z2, zs[k]);
        printf("# coil axis z = %4.1f mm: Bz %.6g T, Biot-Savart %.6g T (%.4f %%), Br %.2g T\n",
               zs[k] / MM, B[1], want, 100 * (B[1] / want - 1), B[0]);
        assert_true(want < 0);
        assert_true(fabs(B[1] / want - 1) < 2e-3);
        assert_true(fabs(B[0]) < 1e-3 * fabs(want));
    }
    /* mutual inductance per turn pair, coil to pickup: FEM linkage
     * (1 / S_p) int a dV / I against Maxwell's filament formula integrated over
     * both sections (6 x 6 Gauss points each; no singularity, they are apart) */
    double I = J * (a2 - a1) * (z2 - z1), Sp = (b2 - b1) * (w2 - w1);
    double M = vc_fem_region_integral_A(f, 3) / Sp / I, Mx = 0.0;
    static const double q6[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                 0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
    static const double w6[6] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                 0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            for (int p2 = 0; p2 < 6; p2++)
                for (int q = 0; q < 6; q++) {
                    double ra = a1 + 0.5 * (a2 - a1) * (1 + q6[i]), za = z1 + 0.5 * (z2 - z1) * (1 + q6[j]);
                    double rb = b1 + 0.5 * (b2 - b1) * (1 + q6[p2]), zb = w1 + 0.5 * (w2 - w1) * (1 + q6[q]);
                    double wq = 0.0625 * w6[i] * w6[j] * w6[p2] * w6[q];
                    Mx += wq * maxwell_M(ra, za, rb, zb);
                }
    printf("# mutual inductance coil-pickup: FEM %.6g H, Maxwell %.6g H (%.4f %%)\n", M, Mx,
           100 * (M / Mx - 1));
    assert_true(fabs(M / Mx - 1) < 2e-3);
    vc_fem_free(&f);
    vc_mesh_free(&m);
}

/* Nagaoka's coefficient of a current sheet of radius a and length l
 * (Nagaoka, J. Coll. Sci. Tokyo 27 (1909); Rosa & Grover, Bull. Bur. Std. 8
 * (1912) eq. 75): L = mu0 pi a^2 N^2 / l * K,
 *     K = 4 / (3 pi k') [(k'^2 / k^2)(K(k) - E(k)) + E(k) - k],
 * k = 2 a / sqrt(4 a^2 + l^2), k' = sqrt(1 - k^2) (exact, elliptic integrals). */
static double nagaoka_L(double a, double l, double N)
{
    double k = 2 * a / sqrt(4 * a * a + l * l), kp = sqrt(1 - k * k);
    double K = gsl_sf_ellint_Kcomp(k, GSL_PREC_DOUBLE), E = gsl_sf_ellint_Ecomp(k, GSL_PREC_DOUBLE);
    double KN = 4.0 / (3.0 * VC_PI * kp) * (kp * kp / (k * k) * (K - E) + E - k);
    return MU0 * VC_PI * a * a * N * N / l * KN;
}

/* A thin solenoid of wall t and mean radius a: L from the energy 2 W / I^2 and
 * from the flux linkage (N / S) int a dV / I. A wall of uniform current
 * differs from Nagaoka's current sheet to first order in t (the ends' field
 * sees the section; measured: -1.59, -0.85, -0.48, -0.29 % at a / t = 25, 50,
 * 100, 200), so the sheet is the Richardson limit 2 L(t / 2) - L(t) of the
 * walls a / 50 and a / 100. */
static double solenoid_L(double a, double l, double t, double N, double scale, double *L_flux,
                         int *ntri)
{
    const double I = 1.0;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    double ext = fmax(l, 2 * a);
    box(&g, 12 * ext, fmin(a, l) / 20, ext);
    g.n_pieces = 1;
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, t / 2, a - t / 2, -l / 2, a + t / 2, l / 2);
    vc_mesh *m = mesh_of(&g, scale);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    double S = t * l;
    vc_fem_region_props p = linear(1, N * I / S);
    assert_int_equal(vc_fem_set_region(f, 1, &p, &err), VC_OK);
    solve_ok(f);
    double L = 2 * vc_fem_energy(f) / (I * I);
    *L_flux = N / S * vc_fem_region_integral_A(f, 1) / I;
    *ntri = m->n_tri;
    vc_fem_free(&f);
    vc_mesh_free(&m);
    return L;
}

/* The long solenoid (l = 10 a) against Nagaoka's sheet as the Richardson
 * limit of two walls, and against Wheeler's formula. */
static void test_solenoid_inductance(void **state)
{
    (void)state;
    const double a = 10 * MM, N = 100, l = 100 * MM;
    double Lf1, Lf2;
    int n1, n2;
    double L1 = solenoid_L(a, l, a / 50, N, 1.0, &Lf1, &n1);
    double L2 = solenoid_L(a, l, a / 100, N, 1.0, &Lf2, &n2);
    double L = 2 * L2 - L1, want = nagaoka_L(a, l, N);
    printf("# solenoid a = 10 mm, l = %g mm: L %.6g H (a/t = 50), %.6g H (a/t = 100), sheet "
           "limit %.6g H, Nagaoka %.6g H (%.4f %%), %d + %d triangles\n",
           l / MM, L1, L2, L, want, 100 * (L / want - 1), n1, n2);
    assert_true(fabs(L / want - 1) < 2e-3);
    /* the energy and the flux linkage are the same number (a linear problem) */
    assert_true(fabs(Lf1 / L1 - 1) < 1e-6 && fabs(Lf2 / L2 - 1) < 1e-6);
    /* and the wall's effect is real: one wall alone misses by more */
    assert_true(fabs(L1 / want - 1) > 3e-3);
    /* Wheeler (Proc. IRE 16 (1928) 1398): L = mu0 N^2 pi a^2 / (l + 0.9 a),
     * about 1 % for l > 0.8 diameter */
    double wh = MU0 * N * N * VC_PI * a * a / (l + 0.9 * a);
    printf("# Wheeler %.6g H (%.3f %%)\n", wh, 100 * (L / wh - 1));
    assert_true(fabs(L / wh - 1) < 0.01);
}

/* The exact inductance of a wall of uniform current (radii a1..a2, length l,
 * N turns): the self-energy of the section as Maxwell's filament formula
 * integrated over both sections,
 *     L = (N / S)^2 int int dr1 dr2 int int dz1 dz2 M(r1, r2, z1 - z2)
 *       = (N / S)^2 int int dr1 dr2 2 int_0^l (l - u) M(r1, r2, u) du,
 * by adaptive quadrature (GSL QAGS for the log singularity at u = 0 when
 * r1 = r2, QAGP with r1 as a break point for the kink along r1 = r2). */
typedef struct {
    double r1, r2, l, a1, a2;
    gsl_integration_workspace *wu, *wr;
} wall_q;

static double wall_fu(double u, void *p)
{
    const wall_q *q = p;
    return (q->l - u) * maxwell_M(q->r1, 0.0, q->r2, u);
}

static double wall_fr2(double r2, void *p)
{
    wall_q *q = p;
    q->r2 = r2;
    gsl_function F = {wall_fu, q};
    double res = 0.0, er;
    gsl_integration_qags(&F, 0.0, q->l, 0.0, 1e-10, 1000, q->wu, &res, &er);
    return 2.0 * res;
}

static double wall_fr1(double r1, void *p)
{
    wall_q *q = p;
    q->r1 = r1;
    gsl_function F = {wall_fr2, q};
    double pts[3] = {q->a1, r1, q->a2}, res = 0.0, er;
    gsl_integration_qagp(&F, pts, 3, 0.0, 1e-9, 1000, q->wr, &res, &er);
    return res;
}

static double wall_exact_L(double a1, double a2, double l, double N)
{
    /* the last answer is kept: two tests ask for the same wall */
    static double last[5];
    if (last[0] == a1 && last[1] == a2 && last[2] == l && last[3] == N)
        return last[4];
    wall_q q = {0, 0, l, a1, a2, gsl_integration_workspace_alloc(1000),
                gsl_integration_workspace_alloc(1000)};
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(1000);
    assert_non_null(q.wu);
    assert_non_null(q.wr);
    assert_non_null(w);
    gsl_function F = {wall_fr1, &q};
    double res = 0.0, er;
    assert_int_equal(gsl_integration_qag(&F, a1, a2, 0.0, 1e-8, 1000, GSL_INTEG_GAUSS15, w, &res,
                                         &er),
                     GSL_SUCCESS);
    gsl_integration_workspace_free(w);
    gsl_integration_workspace_free(q.wu);
    gsl_integration_workspace_free(q.wr);
    double S = (a2 - a1) * l;
    last[0] = a1;
    last[1] = a2;
    last[2] = l;
    last[3] = N;
    last[4] = N * N / (S * S) * res;
    return last[4];
}

/* The short solenoid (l = a) against the exact inductance of the same wall.
 * Its former -0.32 % against Nagaoka's sheet (the Richardson limit of walls
 * a/50 and a/100 at size_scale 1) was the mesh, not the physics: the FEM
 * misses the exact walls by -0.40 % and -0.36 % there (two elements across
 * the wall), and the two-wall limit carries 2 (-0.36) - (-0.40) = -0.32 %
 * into the sheet. The exact walls' own limit is Nagaoka to 0.01 %, which
 * checks the quadrature. Halving the mesh must cut the error with order > 1.5
 * and bring it under 0.2 %. */
static void test_short_solenoid_exact(void **state)
{
    (void)state;
    const double a = 10 * MM, l = 10 * MM, N = 100, t = a / 50;
    double W1 = wall_exact_L(a - t / 2, a + t / 2, l, N);
    double W2 = wall_exact_L(a - t / 4, a + t / 4, l, N);
    double sheet = 2 * W2 - W1, nag = nagaoka_L(a, l, N);
    printf("# short solenoid a = l = 10 mm: exact walls a/t = 50: %.7g H, a/t = 100: %.7g H, "
           "their sheet limit %.7g H vs Nagaoka %.7g H (%.4f %%)\n",
           W1, W2, sheet, nag, 100 * (sheet / nag - 1));
    assert_true(fabs(sheet / nag - 1) < 5e-4);
    double e[2], Lf[2];
    int nt[2];
    const double scale[2] = {1.0, 0.5};
    for (int k = 0; k < 2; k++) {
        double L = solenoid_L(a, l, t, N, scale[k], &Lf[k], &nt[k]);
        e[k] = L / W1 - 1;
        printf("# short solenoid a/t = 50, size_scale %g: FEM %.7g H vs exact wall %.7g H "
               "(%.4f %%), %d triangles\n",
               scale[k], L, W1, 100 * e[k], nt[k]);
        assert_true(fabs(Lf[k] / L - 1) < 1e-6);
    }
    double order = log(fabs(e[0] / e[1])) / log(2.0);
    printf("# short solenoid: observed order %.2f\n", order);
    assert_true(e[0] < 0 && e[1] < 0); /* the energy converges from below (a linear problem) */
    assert_true(order > 1.5);
    assert_true(fabs(e[1]) < 2e-3);
}

/* A uniformly magnetised sphere (Br along z, recoil permeability 1) in air:
 * inside B = (2/3) Br, uniform (Jackson 5.10, eq. 5.104). At three mesh
 * densities (edge length halved each time) the error of the mean over the
 * sphere must fall with order > 1.5 (first-order triangles: O(h^2) in the
 * energy, and the polygonal sphere's volume error is O(h^2) too), and on the
 * finest mesh the mean and a point value are within 0.2 %; B_r's mean vanishes. */
static double sphere_mean(double scale, double B[2], double Bc[2], int *ntri)
{
    const double R = 10 * MM, Br = 1.2;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 25 * R, 1 * MM, 25 * MM);
    g.n_pieces = 1;
    g.piece[0] = disc("magnet", VC_REGION_MAGNET, 0.4 * MM, 0.0, R);
    vc_mesh *m = mesh_of(&g, scale);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    vc_fem_region_props p = linear(1, 0);
    p.material = VC_FEM_MAT_MAGNET;
    p.Br_T[1] = Br;
    assert_int_equal(vc_fem_set_region(f, 1, &p, &err), VC_OK);
    solve_ok(f);
    double vol;
    vc_fem_region_mean_B(f, 1, B, &vol);
    assert_int_equal(vc_fem_B_at(f, 0.3 * R, 0.0, Bc, &err), VC_OK);
    *ntri = m->n_tri;
    vc_fem_free(&f);
    vc_mesh_free(&m);
    return fabs(B[1] / (2 * Br / 3) - 1);
}

static void test_magnetised_sphere(void **state)
{
    (void)state;
    const double Br = 1.2, scale[3] = {2.0, 1.0, 0.5};
    double e[3], B[2], Bc[2];
    for (int k = 0; k < 3; k++) {
        int nt;
        e[k] = sphere_mean(scale[k], B, Bc, &nt);
        printf("# sphere, size_scale %g: mean B (%.2g, %.6g) T, at r = 0.3 R %.6g T, want %.6g T "
               "(error %.3e), %d triangles\n",
               scale[k], B[0], B[1], Bc[1], 2 * Br / 3, e[k], nt);
    }
    double order = log(e[1] / e[2]) / log(2.0);
    printf("# sphere: observed order %.2f (%.2f on the coarser pair)\n", order,
           log(e[0] / e[1]) / log(2.0));
    assert_true(order > 1.5);
    assert_true(e[2] < 2e-3);
    assert_true(fabs(Bc[1] / (2 * Br / 3) - 1) < 2e-3);
    assert_true(fabs(B[0]) < 2e-3 * Br);
}

/* A ring coil beside a magnetised sphere: the force on the ring by Lorentz
 * (int J B_r dV for a current along -phi) and by the weighted Maxwell stress
 * must agree within 0.5 %, and both match the sphere's exterior dipole field
 * (m = 4 pi R^3 Br / (3 mu0), B_r = 3 mu0 m r z / (4 pi rho^5)) integrated over
 * the section by 8 x 8 Gauss points within 0.5 %. */
static void test_force_on_ring(void **state)
{
    (void)state;
    const double R = 8 * MM, Br = 1.2, J = 5e6;
    const double r0 = 12 * MM, r1 = 14 * MM, z0 = 4 * MM, z1 = 8 * MM;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 0.25, 1 * MM, 20 * MM);
    g.n_pieces = 2;
    g.piece[0] = disc("magnet", VC_REGION_MAGNET, 0.4 * MM, 0.0, R);
    g.piece[1] = vc_axi_rect("coil", VC_REGION_COIL, 0.25 * MM, r0, z0, r1, z1);
    vc_mesh *m = mesh_of(&g, 0.5);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    vc_fem_region_props p = linear(1, 0);
    p.material = VC_FEM_MAT_MAGNET;
    p.Br_T[1] = Br;
    assert_int_equal(vc_fem_set_region(f, 1, &p, &err), VC_OK);
    solve_ok(f);
    /* the coil's force in the magnet's field: J given to the force, not to the solve */
    double Jr[3] = {0, 0, J}, FL[2], FS[2];
    int body[3] = {0, 0, 1};
    vc_fem_force_lorentz(f, body, Jr, FL);
    /* stress on the coil alone needs its own field: solve magnet + coil */
    vc_fem_region_props c = linear(1, J);
    assert_int_equal(vc_fem_set_region(f, 2, &c, &err), VC_OK);
    solve_ok(f);
    assert_int_equal(vc_fem_force_stress(f, body, 1.5 * MM, NULL, FS, &err), VC_OK);
    static const double gx8[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                  -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                  0.7966664774136267,  0.9602898564975363};
    static const double gw8[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                  0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                  0.2223810344533745, 0.1012285362903763};
    double mdip = 4 * VC_PI * R * R * R * Br / (3 * MU0), Fd = 0.0;
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 8; j++) {
            double r = r0 + 0.5 * (r1 - r0) * (1 + gx8[i]), z = z0 + 0.5 * (z1 - z0) * (1 + gx8[j]);
            double rho = hypot(r, z), Brr = 3 * MU0 * mdip * r * z / (4 * VC_PI * pow(rho, 5));
            Fd += 0.25 * (r1 - r0) * (z1 - z0) * gw8[i] * gw8[j] * J * Brr * 2 * VC_PI * r;
        }
    printf("# ring force: Lorentz %.6g N, stress %.6g N (%.3f %%), dipole %.6g N (%.3f %%)\n",
           FL[1], FS[1], 100 * (FS[1] / FL[1] - 1), Fd, 100 * (FL[1] / Fd - 1));
    assert_true(Fd > 0);
    assert_true(fabs(FS[1] / FL[1] - 1) < 5e-3);
    assert_true(fabs(FL[1] / Fd - 1) < 5e-3);
    vc_fem_free(&f);
    vc_mesh_free(&m);
}

/* The open boundary (fem/fem_axi_open.c) on a sphere twice the magnet's
 * radius. Outside a uniformly magnetised sphere the field is exactly a dipole,
 * the map's first mode, so the interior stays B = (2/3) Br (Jackson 5.104) and
 * the exterior potential the dipole's A_phi = Br R^3 sin(theta) / (3 rho^2)
 * (sampled at rho = 1.5 R in the mid-plane: A is the nodal unknown, second
 * order, where a point value of B is the element's constant), with the
 * domain's edge at 2 R; A = 0 on the same circle instead squeezes the flux and
 * misses both by percents. */
static double open_sphere(int open, double *Bin, double *Bax, int *ntri)
{
    const double R = 10 * MM, Br = 1.2;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 2 * R, 0.5 * MM, 1 * MM);
    g.far_circle = 1;
    g.n_pieces = 1;
    g.piece[0] = disc("magnet", VC_REGION_MAGNET, 0.3 * MM, 0.0, R);
    vc_mesh *m = mesh_of(&g, 1.0);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    if (open)
        assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, &err), VC_OK);
    vc_fem_region_props p = linear(1, 0);
    p.material = VC_FEM_MAT_MAGNET;
    p.Br_T[1] = Br;
    assert_int_equal(vc_fem_set_region(f, 1, &p, &err), VC_OK);
    solve_ok(f);
    double B[2];
    vc_fem_region_mean_B(f, 1, B, NULL);
    *Bin = B[1];
    double A[4];
    assert_int_equal(vc_fem_sample_grid(f, 1.5 * R, 1.5 * R + 1e-6, 2, -1e-6, 1e-6, 2, NULL, A,
                                        &err),
                     VC_OK);
    *Bax = -0.25 * (A[0] + A[1] + A[2] + A[3]); /* a = -A_phi */
    *ntri = m->n_tri;
    vc_fem_free(&f);
    vc_mesh_free(&m);
    return 2 * Br / 3;
}

static void test_open_sphere(void **state)
{
    (void)state;
    double bi[2], ba[2];
    int nt;
    double want = 0.0;
    for (int open = 0; open < 2; open++)
        want = open_sphere(open, &bi[open], &ba[open], &nt);
    double want_ax = 1.2 * 10 * MM / (3 * 1.5 * 1.5);
    printf("# sphere in a circle of 2 R (%d triangles): interior B %.6g T open (%.4f %%), %.6g T "
           "with A = 0 (%.3f %%); A_phi at rho = 1.5 R, z = 0: %.6g Wb/m open (%.3f %%), %.6g "
           "with A = 0 (%.2f %%), dipole %.6g Wb/m\n",
           nt, bi[1], 100 * (bi[1] / want - 1), bi[0], 100 * (bi[0] / want - 1), ba[1],
           100 * (ba[1] / want_ax - 1), ba[0], 100 * (ba[0] / want_ax - 1), want_ax);
    assert_true(fabs(bi[1] / want - 1) < 2e-3);
    assert_true(fabs(ba[1] / want_ax - 1) < 2e-3);
    /* the truncation the open boundary removes is large at this size */
    assert_true(fabs(bi[0] / want - 1) > 1e-2);
    assert_true(fabs(ba[0] / want_ax - 1) > 5e-2);
}

/* A short coil's L with the open boundary at 2.5 coil sizes against the exact
 * wall (many modes: the coil is not a dipole at that distance), and against
 * A = 0 on the same circle. */
static void test_open_coil_inductance(void **state)
{
    (void)state;
    const double a = 10 * MM, l = 10 * MM, N = 100, t = a / 50, I = 1.0;
    double W = wall_exact_L(a - t / 2, a + t / 2, l, N), L[2];
    int nt = 0;
    for (int open = 0; open < 2; open++) {
        vc_axi_geom g;
        memset(&g, 0, sizeof g);
        box(&g, 2.5 * hypot(a, l / 2), a / 20, 1.5 * MM);
        g.far_circle = 1;
        g.n_pieces = 1;
        g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, t / 2, a - t / 2, -l / 2, a + t / 2, l / 2);
        vc_mesh *m = mesh_of(&g, 0.5);
        vc_fem *f = NULL;
        vc_error err;
        assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
        if (open)
            assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, &err), VC_OK);
        vc_fem_region_props p = linear(1, N * I / (t * l));
        assert_int_equal(vc_fem_set_region(f, 1, &p, &err), VC_OK);
        solve_ok(f);
        L[open] = 2 * vc_fem_energy(f) / (I * I);
        double Lf = N / (t * l) * vc_fem_region_integral_A(f, 1) / I;
        /* the energy includes the exterior's (1/2) a^T K_open a: it must still
         * equal the flux linkage */
        assert_true(fabs(Lf / L[open] - 1) < 1e-6);
        nt = m->n_tri;
        vc_fem_free(&f);
        vc_mesh_free(&m);
    }
    printf("# short coil in a circle of 2.5 sizes (%d triangles): L %.7g H open (%.4f %%), "
           "%.7g H with A = 0 (%.3f %%), exact wall %.7g H\n",
           nt, L[1], 100 * (L[1] / W - 1), L[0], 100 * (L[0] / W - 1), W);
    assert_true(fabs(L[1] / W - 1) < 2e-3);
    assert_true(L[0] / W - 1 < -1e-2);
}

/* Speed: the same mesh (the long solenoid's coil plus a magnetised sphere and
 * an iron ring on a B-H curve, so Newton runs) solved planar and axisymmetric.
 * The axisymmetric engine is the planar assembly with other weights, so the
 * CPU time must be within 1.5x (best of three each; measured about 1.0x). */
static double timed_solve(vc_mesh *m, int axi, const vc_fem_bh *bh, int *steps)
{
    m->axisymmetric = axi;
    double best = HUGE_VAL;
    for (int rep = 0; rep < 3; rep++) {
        vc_fem *f = NULL;
        vc_error err;
        assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
        vc_fem_region_props c = linear(1, 2e6), mg = linear(1.05, 0), fe = linear(1, 0);
        mg.material = VC_FEM_MAT_MAGNET;
        mg.Br_T[1] = 1.2;
        fe.material = VC_FEM_MAT_BH;
        fe.bh = bh;
        assert_int_equal(vc_fem_set_region(f, 1, &c, &err), VC_OK);
        assert_int_equal(vc_fem_set_region(f, 2, &mg, &err), VC_OK);
        assert_int_equal(vc_fem_set_region(f, 3, &fe, &err), VC_OK);
        vc_fem_solve_opts o;
        vc_fem_solve_opts_default(&o);
        vc_fem_solve_info info;
        if (vc_fem_solve(f, &o, &info, NULL, NULL, &err) != VC_OK)
            fail_msg("solve: %s", err.msg);
        best = fmin(best, info.solve_cpu_s);
        *steps = info.newton_iterations;
        vc_fem_free(&f);
    }
    return best;
}

static void test_speed_vs_planar(void **state)
{
    (void)state;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 0.2, 0.5 * MM, 10 * MM);
    g.n_pieces = 3;
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, 0.2 * MM, 10 * MM, -5 * MM, 12 * MM, 5 * MM);
    g.piece[1] = disc("magnet", VC_REGION_MAGNET, 0.3 * MM, 0.0, 6 * MM);
    g.piece[2] = vc_axi_rect("iron", VC_REGION_IRON, 0.3 * MM, 14 * MM, -8 * MM, 17 * MM, 8 * MM);
    vc_mesh *m = mesh_of(&g, 1.0);
    vc_fem_bh *bh = NULL;
    vc_error err;
    const double H[] = {0, 100, 300, 1000, 3000, 10000, 100000};
    const double B[] = {0, 0.5, 1.0, 1.4, 1.6, 1.8, 2.2};
    assert_int_equal(vc_fem_bh_new(H, B, 7, "test steel", &bh, &err), VC_OK);
    int sp, sa;
    double tp = timed_solve(m, 0, bh, &sp), ta = timed_solve(m, 1, bh, &sa);
    printf("# speed at %d triangles: planar %.4f s CPU (%d Newton steps), axisymmetric %.4f s "
           "(%d steps): %.2fx\n",
           m->n_tri, tp, sp, ta, sa, ta / tp);
    assert_true(ta < 1.5 * tp);
    vc_fem_bh_free(&bh);
    vc_mesh_free(&m);
}

/* Refused: a Neumann or open condition on an axisymmetric model, a node at
 * r < 0, pieces outside the box, a piece on the air's label corner. */
static void test_round_errors(void **state)
{
    (void)state;
    vc_axi_geom g;
    memset(&g, 0, sizeof g);
    box(&g, 20 * MM, 2 * MM, 4 * MM);
    g.n_pieces = 1;
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, 1 * MM, 2 * MM, -2 * MM, 4 * MM, 2 * MM);
    vc_mesh *m = mesh_of(&g, 1.0);
    vc_fem *f = NULL;
    vc_error err;
    assert_int_equal(vc_fem_new(m, &f, &err), VC_OK);
    assert_int_equal(vc_fem_set_bc(f, VC_BND_SYM_X, VC_FEM_BC_NEUMANN, &err), VC_ERR_INPUT);
    assert_int_equal(vc_fem_set_bc(f, VC_BND_SYM_X, VC_FEM_BC_DIRICHLET, &err), VC_OK);
    /* the open boundary on a box: refused at the solve (not on a circle) */
    assert_int_equal(vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, &err), VC_OK);
    vc_fem_region_props cp = linear(1, 1e6);
    assert_int_equal(vc_fem_set_region(f, 1, &cp, &err), VC_OK);
    vc_fem_solve_opts so;
    vc_fem_solve_opts_default(&so);
    vc_fem_solve_info si;
    assert_int_equal(vc_fem_solve(f, &so, &si, NULL, NULL, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "circle"));
    vc_fem_free(&f);
    m->xy[0] -= 1.0; /* a node at r < 0 */
    assert_int_equal(vc_fem_new(m, &f, &err), VC_ERR_INPUT);
    assert_null(f);
    vc_mesh_free(&m);
    vc_pslg *p = NULL;
    g.piece[0].rect_m[2] = 30 * MM;
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_ERR_INPUT);
    assert_null(p);
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, 1 * MM, -1 * MM, -2 * MM, 4 * MM, 2 * MM);
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_ERR_INPUT);
    g.piece[0] = vc_axi_rect("corner", VC_REGION_IRON, 1 * MM, 10 * MM, 10 * MM, 20 * MM, 20 * MM);
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_ERR_INPUT);
    g.h_air = 0;
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_ERR_INPUT);
    /* the far circle: a piece reaching past it */
    g.h_air = 2 * MM;
    g.far_circle = 1;
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, 1 * MM, 2 * MM, 12 * MM, 16 * MM, 14 * MM);
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_ERR_INPUT);
    assert_null(p);
    g.piece[0] = vc_axi_rect("coil", VC_REGION_COIL, 1 * MM, 2 * MM, 10 * MM, 10 * MM, 14 * MM);
    assert_int_equal(vc_geom_axi_build(&g, &p, &err), VC_OK);
    vc_pslg_free(&p);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uniform_field_exact),
        cmocka_unit_test(test_coil_axis_field),
        cmocka_unit_test(test_solenoid_inductance),
        cmocka_unit_test(test_short_solenoid_exact),
        cmocka_unit_test(test_magnetised_sphere),
        cmocka_unit_test(test_force_on_ring),
        cmocka_unit_test(test_open_sphere),
        cmocka_unit_test(test_open_coil_inductance),
        cmocka_unit_test(test_speed_vs_planar),
        cmocka_unit_test(test_round_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
