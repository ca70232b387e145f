/* test_fem_actuator.c - materials files and the actuator entry point on CGAL
 * meshes of the default design (coarse meshes: size_scale 2, a few thousand
 * triangles, so the whole file runs in about a second). */
#define _DEFAULT_SOURCE /* mkstemps */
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
#include <unistd.h>

#include "core/fileio.h"
#include "fem/fem.h"
#include "tests/support/testutil.h"

static void test_material_files(void **state)
{
    (void)state;
    static const char *const files[] = {"data/materials/1010.csv", "data/materials/pure_iron.csv",
                                        "data/materials/m19_silicon.csv"};
    vc_error err;
    for (int k = 0; k < 3; k++) {
        vc_fem_bh *c = NULL;
        vc_status st = vc_fem_bh_read(files[k], &c, &err);
        if (st != VC_OK)
            fail_msg("%s: %s", files[k], err.msg);
        /* every table saturates: dB/dH at 5 T is within 1 % of mu0 */
        double dH;
        vc_fem_bh_H(c, 5.0, &dH);
        assert_true(fabs(1.0 / (dH * VC_FEM_MU0) - 1.0) < 0.01);
        vc_fem_bh_free(&c);
    }
    vc_fem_magnet_grade g;
    assert_int_equal(vc_fem_magnet_lookup("data/materials/magnets.csv", "N42", &g, &err), VC_OK);
    assert_int_equal(g.grade, 42);
    assert_true(fabs(g.Br_T - 1.30) < 1e-12 && fabs(g.mu_rec - 1.05) < 1e-12);
    assert_int_equal(vc_fem_magnet_lookup("data/materials/magnets.csv", "N35", &g, &err), VC_OK);
    assert_int_equal(vc_fem_magnet_lookup("data/materials/magnets.csv", "N52", &g, &err), VC_OK);
    assert_int_equal(vc_fem_magnet_lookup("data/materials/magnets.csv", "N99", &g, &err),
                     VC_ERR_INPUT);
    assert_int_equal(vc_fem_magnet_lookup("data/materials/magnets.csv", "strong", &g, &err),
                     VC_ERR_INPUT);
    /* a non-monotone table is rejected naming the file and its line */
    char *path = vc_test_tmpfile("# test\nH_A_per_m,B_T\n0,0\n100,0.5\n200,0.9\n150,1.1\n", ".csv");
    vc_fem_bh *c = NULL;
    assert_int_equal(vc_fem_bh_read(path, &c, &err), VC_ERR_INPUT);
    assert_null(c);
    assert_int_equal(err.line, 6);
    assert_string_equal(err.file, path);
    unlink(path);
    free(path);
    path = vc_test_tmpfile("H_A_per_m,B\n0,0\n100,0.5\n200,0.9\n", ".csv");
    assert_int_equal(vc_fem_bh_read(path, &c, &err), VC_ERR_INPUT); /* column B_T missing */
    unlink(path);
    free(path);
}

static void coarse(vc_fem_actuator_in *in)
{
    vc_fem_actuator_in_default(in);
    in->mesh.size_scale = 2.0;
}

static void solve(const vc_fem_actuator_in *in, vc_fem_actuator_out *out, vc_fem_actuator **act)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_fem_actuator_solve(in, out, act, NULL, NULL, &err) != VC_OK)
        fail_msg("actuator: %s", err.msg);
    printf("# %s %s: %d tri, %d Newton, B_gap %.5f T (centre %.5f), iron max %.3f T (far %.3f, "
           "wall %.3f), Kf %.4f N/A (Lorentz %.4f, stress %.4f), force %.4f N, L %.4f mH "
           "(energy %.4f), psi %.3g Wb\n",
           vc_symmetry_str(in->geom.symmetry), in->open_boundary ? "open" : "A = 0",
           out->triangles, out->newton_iterations, out->B_gap_mean_T, out->B_gap_center_T,
           out->B_iron_max_T, out->B_iron_far_max_T, out->B_wall_mid_T, out->Kf_N_per_A,
           out->Kf_lorentz_N_per_A, out->Kf_stress_N_per_A, out->force_N, 1e3 * out->L_H,
           1e3 * out->L_energy_H, out->flux_linkage_Wb);
}

/* The default design, quarter model: the figures are consistent with each
 * other. Kf with no current is 2 N l <Bx> by definition; the Lorentz form with
 * a unit current equals it (same field, same quadrature: 1e-9); the Maxwell
 * stress agrees within 0.5 % (measured 0.05 %); L from flux linkage and from
 * energy (interior plus the open boundary's exterior) agree to rounding (1e-6):
 * for the linear coil problem 2 W = psi I holds exactly, so a missing exterior
 * term or a wrong mirror factor shows. The gap field lies between the paper's FEM (0.75 T) and the ideal
 * 1-D circuit (0.92 T). */
static void test_default_quarter(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    coarse(&in);
    vc_fem_actuator_out out;
    vc_fem_actuator *act = NULL;
    solve(&in, &out, &act);
    assert_int_equal(out.mirror, 4);
    assert_true(out.B_gap_mean_T > 0.7 && out.B_gap_mean_T < 0.92);
    assert_true(fabs(out.Kf_N_per_A - 2 * in.turns * in.length_m * out.B_gap_mean_T) < 1e-12);
    assert_true(fabs(out.Kf_lorentz_N_per_A / out.Kf_N_per_A - 1) < 1e-9);
    assert_true(fabs(out.Kf_stress_N_per_A / out.Kf_N_per_A - 1) < 0.005);
    assert_true(fabs(out.L_energy_H / out.L_H - 1) < 1e-6);
    assert_true(out.B_iron_far_max_T <= out.B_iron_max_T);
    assert_true(out.residual <= 1e-10);
    assert_true(out.force_N == 0.0);
    /* plots and VTK: the mesh and the field stay available */
    vc_fem *f = vc_fem_actuator_engine(act);
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    double *nb = malloc((size_t)m->n_nodes * sizeof *nb);
    vc_fem_node_absB(f, nb);
    double mx = 0;
    for (int i = 0; i < m->n_nodes; i++)
        mx = fmax(mx, nb[i]);
    assert_true(mx > 1.0 && mx < 3.0);
    free(nb);
    double g[6 * 4], a[6 * 4];
    vc_error err;
    assert_int_equal(vc_fem_sample_grid(f, 0.0, 0.2, 6, 0.0, 0.02, 4, g, a, &err), VC_OK);
    assert_true(isnan(g[5]));       /* (0.2, 0) lies outside the r = 0.11 circle */
    assert_true(g[1] > 0.0 && !isnan(a[1]));
    /* sweeps: a new current on the same mesh reuses it and the analysis; the
     * force is linear in the current in the quarter model */
    in.current_A = 2.0;
    vc_fem_actuator_out o2;
    assert_int_equal(vc_fem_actuator_resolve(act, &in, &o2, NULL, NULL, &err), VC_OK);
    assert_true(fabs(o2.force_N - 2.0 * out.Kf_N_per_A) < 1e-9 * o2.force_N);
    assert_true(fabs(o2.flux_linkage_Wb - 2.0 * o2.L_H) < 1e-12);
    /* the field map (vc_fem_plot_field): a PNG whose height follows the quarter frame
     * (500 to 1600 px), refused into a missing folder with no file left there */
    char png[] = "/tmp/vc_fem_plotXXXXXX.png";
    int fd = mkstemps(png, 4);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(vc_fem_plot_field(png, act, &in.geom, "test", &err), VC_OK);
    char *data = NULL;
    size_t len = 0;
    assert_int_equal(vc_file_read_all(png, &data, &len, &err), VC_OK);
    assert_true(len > 1000 && memcmp(data, "\x89PNG", 4) == 0);
    const unsigned char *u = (const unsigned char *)data;
    int w = (u[16] << 24) | (u[17] << 16) | (u[18] << 8) | u[19];
    int h = (u[20] << 24) | (u[21] << 16) | (u[22] << 8) | u[23];
    assert_int_equal(w, 900);
    assert_true(h >= 500 && h <= 1600);
    free(data);
    unlink(png);
    assert_true(vc_fem_plot_field("/nonexistent/dir/f.png", act, &in.geom, "t", &err) != VC_OK);
    assert_int_equal(access("/nonexistent/dir/f.png", F_OK), -1);
    /* the field file (vc_fem_write_vtu): the mesh's nodes and |B| */
    char vtu[] = "/tmp/vc_fem_vtuXXXXXX.vtu";
    fd = mkstemps(vtu, 4);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(vc_fem_write_vtu(act, vtu, &err), VC_OK);
    assert_int_equal(vc_file_read_all(vtu, &data, &len, &err), VC_OK);
    char np[64];
    snprintf(np, sizeof np, "NumberOfPoints=\"%d\"", m->n_nodes);
    assert_non_null(strstr(data, np));
    assert_non_null(strstr(data, "absB_T"));
    free(data);
    unlink(vtu);
    vc_fem_actuator_free(&act);
    assert_null(act);
    vc_fem_actuator_free(&act);
}

/* Half model with 2 A through the coil (magnets and coil solved together, the
 * iron's permeability responds to both): the force per ampere is within 1 %
 * of the quarter model's superposition (the coil's field shifts the iron's
 * operating point only slightly), Lorentz and stress agree within 1 %; with no
 * current the gap field equals the quarter model's within the difference of
 * the two CGAL meshes (0.3 %). */
static void test_half_coupled(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    coarse(&in);
    vc_fem_actuator_out q, h0, h2;
    solve(&in, &q, NULL);
    in.geom.symmetry = VC_SYM_HALF;
    solve(&in, &h0, NULL);
    assert_int_equal(h0.mirror, 2);
    assert_true(fabs(h0.B_gap_mean_T / q.B_gap_mean_T - 1) < 0.003);
    in.current_A = 2.0;
    solve(&in, &h2, NULL);
    assert_true(fabs(h2.Kf_N_per_A / q.Kf_N_per_A - 1) < 0.01);
    assert_true(fabs(h2.force_stress_N / h2.force_N - 1) < 0.01);
    assert_true(fabs(h2.L_H / q.L_H - 1) < 0.01);
}

/* The open boundary against a much larger box: the default circle (r = 0.11 m,
 * 5x the device) with the exact open condition, and a box of half-size 1 m
 * with A = 0, give the same gap field within 0.05 % and the same inductance
 * within 1 % (the coil field reaches farthest); A = 0 on the small circle
 * shifts L by more than the open condition does. */
static void test_open_vs_large_box(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    coarse(&in);
    vc_fem_actuator_out op, dsmall, big;
    solve(&in, &op, NULL);
    in.open_boundary = 0;
    solve(&in, &dsmall, NULL);
    in.geom.outer_circle = 0;
    in.geom.outer_radius = 1.0;
    in.geom.h_far = 0.08;
    solve(&in, &big, NULL);
    assert_true(fabs(op.B_gap_mean_T / big.B_gap_mean_T - 1) < 5e-4);
    assert_true(fabs(op.L_H / big.L_H - 1) < 0.01);
    assert_true(fabs(op.L_H / big.L_H - 1) < fabs(dsmall.L_H / big.L_H - 1));
}

/* The nested start (coarse solve, interpolation, fine Newton) converges to the
 * same fine solution as the cold start: gap field and Kf within 1e-8 (both at
 * rtol 1e-10), in fewer Newton steps. */
static void test_nested_start(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    vc_fem_actuator_in_default(&in);
    in.mesh.size_scale = 0.6;
    vc_fem_actuator_out a, b;
    solve(&in, &a, NULL);
    assert_true(a.triangles > 20000);
    in.nested = 0;
    solve(&in, &b, NULL);
    assert_true(fabs(a.B_gap_mean_T / b.B_gap_mean_T - 1) < 1e-8);
    assert_true(fabs(a.Kf_stress_N_per_A / b.Kf_stress_N_per_A - 1) < 1e-8);
    assert_true(a.newton_iterations < b.newton_iterations);
}

/* The iron's peak |B| away from singular points is mesh-independent, the
 * one-element peak is not. The magnets' inner corners touch the iron face at
 * (x_face, magnet.gap / 2): a T-junction of magnet, air pocket and iron where
 * the iron's own outline is straight, so |B| ~ r^(alpha - 1) grows without
 * bound there (Jin, 3rd ed., sec. 4.7 on re-entrant material corners). Halving
 * every edge length (8k -> 33k triangles) makes the element peak grow by
 * more than 3 % (measured 4.6 %: 1.995 -> 2.087 T) while the peak more than
 * 1 mm from every corner and junction moves by less than 1 % (measured
 * 0.35 %: 1.715 -> 1.709 T). If the junction were not counted as singular the
 * two peaks would be the same element and the second check would fail. The growth
 * is checked on the refinement from the bare PSLG (vc_mesh_opts.seed = 0), whose
 * corner elements shrink with every edge length; on the seeded meshes (the default)
 * the element at the junction comes from the split segments and the refinement's band
 * and its peak is not monotone in the density (2.068, 2.194, 2.099, 2.240, 2.107 T at
 * size_scale 1, 0.7, 0.5, 0.35, 0.25): there the far peak's and the wall's checks hold
 * (measured 1.7331 -> 1.7199 T, 0.76 %). */
static void far_peak(int seed)
{
    vc_fem_actuator_in in;
    vc_fem_actuator_in_default(&in);
    in.mesh.seed = seed;
    vc_fem_actuator_out o[2];
    const double scale[2] = {1.0, 0.5};
    const vc_mesh_geom *g = &in.geom;
    double xj = 0.5 * g->coil_thickness + g->coil_clearance + g->magnet_thickness;
    double yj = 0.5 * g->magnet_gap;
    for (int k = 0; k < 2; k++) {
        in.mesh.size_scale = scale[k];
        solve(&in, &o[k], NULL);
        printf("# scale %g: element peak %.4f T at (%.3f, %.3f) mm, far peak %.4f T at "
               "(%.3f, %.3f) mm\n", scale[k], o[k].B_iron_max_T, 1e3 * o[k].B_iron_max_xy_m[0],
               1e3 * o[k].B_iron_max_xy_m[1], o[k].B_iron_far_max_T,
               1e3 * o[k].B_iron_far_max_xy_m[0], 1e3 * o[k].B_iron_far_max_xy_m[1]);
        /* the element peak sits at the junction, the far one at least 1 mm from it */
        assert_true(hypot(o[k].B_iron_max_xy_m[0] - xj, o[k].B_iron_max_xy_m[1] - yj) <
                    0.5 * in.corner_exclude_m);
        assert_true(hypot(o[k].B_iron_far_max_xy_m[0] - xj, o[k].B_iron_far_max_xy_m[1] - yj) >
                    in.corner_exclude_m);
        assert_true(o[k].B_iron_far_max_T < o[k].B_iron_max_T);
    }
    assert_true(o[1].triangles > 3 * o[0].triangles);
    if (!seed)
        assert_true(o[1].B_iron_max_T / o[0].B_iron_max_T - 1 > 0.03);
    assert_true(fabs(o[1].B_iron_far_max_T / o[0].B_iron_far_max_T - 1) < 0.01);
    /* the wall-section mean converges too (measured 1.557 T at both) */
    assert_true(fabs(o[1].B_wall_mid_T / o[0].B_wall_mid_T - 1) < 0.002);
}

static void test_far_peak_mesh_independent(void **state)
{
    (void)state;
    far_peak(0);
    far_peak(1);
}

/* Newton on the default design (grand_key: 12 mm of 1010 steel, saturated at
 * the magnet corners), cold from A = 0 on the default mesh (8k triangles):
 * the relative residual reaches 1e-10 in a handful of steps (measured 8 with
 * the PCG policy, 7 refactoring every step), and with a factorisation at
 * every step the tail is quadratic, r_k+1 <= C r_k^2 with C = 300 once r_k < 2e-4
 * (measured on the seeded default mesh r: 8.1e-5 -> 5.1e-7 -> 2.8e-11, C 78 and 108;
 * before it, 8.0e-5 -> 5.7e-7 -> 3.4e-11, C about 100): an inexact Jacobian (a dropped
 * dnu/dB^2 term) gives a linear tail, r_k+1 ~ 0.1 r_k, which fails both steps
 * (8.1e-6 against 2.0e-6, 5.1e-8 against 7.8e-11). */
static void test_default_newton(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    vc_fem_actuator_in_default(&in);
    vc_fem_actuator_out out;
    vc_fem_actuator *act = NULL;
    solve(&in, &out, &act);
    assert_true(out.newton_iterations <= 10 && out.residual <= 1e-10);
    vc_fem *f = vc_fem_actuator_engine(act);
    vc_fem_solve_opts o = in.solve;
    o.linear = VC_FEM_LIN_REFACTOR;
    o.warm_start = 0;
    vc_fem_solve_info info;
    vc_error err;
    if (vc_fem_solve(f, &o, &info, NULL, NULL, &err) != VC_OK)
        fail_msg("%s", err.msg);
    printf("# default design, refactor every step: %d Newton steps, residuals:",
           info.newton_iterations);
    for (int k = 0; k <= info.newton_iterations && k < 64; k++)
        printf(" %.1e", info.residual_history[k]);
    printf("\n");
    assert_true(info.newton_iterations <= 10 && info.residual <= 1e-10);
    assert_int_equal(info.factorizations, info.newton_iterations);
    int checked = 0;
    for (int k = 0; k < info.newton_iterations; k++) {
        double a = info.residual_history[k], b = info.residual_history[k + 1];
        if (a < 2e-4 && b > 1e-14) {
            assert_true(b <= 300 * a * a);
            checked++;
        }
    }
    assert_true(checked >= 2);
    vc_fem_actuator_free(&act);
}

static void test_actuator_errors(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    coarse(&in);
    vc_fem_actuator_out out;
    vc_error err;
    in.turns = 0;
    assert_int_equal(vc_fem_actuator_solve(&in, &out, NULL, NULL, NULL, &err), VC_ERR_INPUT);
    coarse(&in);
    in.iron_path = "data/materials/no_such.csv";
    assert_int_equal(vc_fem_actuator_solve(&in, &out, NULL, NULL, NULL, &err), VC_ERR_IO);
    coarse(&in);
    in.geom.outer_circle = 0;
    assert_int_equal(vc_fem_actuator_solve(&in, &out, NULL, NULL, NULL, &err), VC_ERR_INPUT);
    coarse(&in);
    in.solve.max_newton = 1;
    vc_fem_actuator *act = NULL;
    assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_ERR_NUMERIC);
    assert_null(act);
    assert_non_null(strstr(err.msg, "residual"));
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_material_files),
        cmocka_unit_test(test_default_quarter),
        cmocka_unit_test(test_half_coupled),
        cmocka_unit_test(test_open_vs_large_box),
        cmocka_unit_test(test_nested_start),
        cmocka_unit_test(test_far_peak_mesh_independent),
        cmocka_unit_test(test_default_newton),
        cmocka_unit_test(test_actuator_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
