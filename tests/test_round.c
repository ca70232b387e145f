/* test_round.c - the round actuator from its design: geometry checks, the FEM
 * solve's consistency (Lorentz against Maxwell stress, energy against flux
 * linkage, Bl against the gap field) and the flat default left alone. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fem/fem.h"

static vc_design_file *load(const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/round_vca.ini", sets, n, &df, &err) != VC_OK)
        fail_msg("load: %s", err.msg);
    return df;
}

/* The shipped design: Bl from the magnets' field, L, force at 2 A.
 * - Lorentz and weighted stress agree within 0.5 % (two methods);
 * - L from 2 W / I^2 and from the linkage agree (the same linear problem);
 * - Bl = N 2 pi r_c <B_r> exactly (r_c the section's centroid radius: the
 *   Lorentz integral of a uniform J is the volume mean of B_r);
 * - the odd part of the coupled force, (F(i) - F(-i)) / 2, is Bl i within 0.5 %
 *   (the reluctance force is even in i; the armature reaction of 2 A is small);
 * - the even part, (F(i) + F(-i)) / 2, is the reluctance force (1/2) i^2 dL/dx
 *   (virtual work; Woodson & Melcher, Electromechanical Dynamics, 3.1) with
 *   dL/dx from L at +-0.25 mm, within 10 % (L is the frozen incremental one). */
static void test_round_vca_fem(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    const vc_design *d = &df->d;
    vc_fem_round_out o, on;
    vc_error err;
    if (vc_fem_round_solve(d, 0.0, 0, 2.0, &o, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    assert_int_equal(vc_fem_round_solve(d, 0.0, 0, -2.0, &on, &err), VC_OK);
    double ri = d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m;
    double ro = ri + d->round.coil_depth_m;
    double rc = 0.5 * (ri + ro); /* volume / (2 pi section) of an annulus of rectangular section */
    double bl = o.turns * 2 * VC_PI * rc * o.B_gap_mean_T;
    printf("# round_vca: %d triangles, N %.0f, B_gap_mean %.4f T (centre %.4f), B_iron_max %.3f T, "
           "Kf %.4f N/A (N 2 pi r B %.4f), L %.4g H (flux %.4g), F(+2 A) %.4f N (stress %.4f), "
           "F(-2 A) %.4f N, solve %.2f s\n",
           o.triangles, o.turns, o.B_gap_mean_T, o.B_gap_center_T, o.B_iron_max_T, o.Kf_N_per_A,
           bl, o.L_H, o.L_flux_H, o.force_N, o.force_stress_N, on.force_N, o.solve_s);
    assert_true(o.B_gap_mean_T > 0.2 && o.B_gap_mean_T < 1.5);
    assert_true(fabs(o.Kf_N_per_A / bl - 1) < 1e-9);
    assert_true(fabs(o.L_flux_H / o.L_H - 1) < 1e-6);
    assert_true(fabs(o.force_stress_N / o.force_N - 1) < 5e-3);
    double odd = 0.5 * (o.force_N - on.force_N), even = 0.5 * (o.force_N + on.force_N);
    vc_fem_round_out lp, lm;
    const double dx = 0.25e-3;
    assert_int_equal(vc_fem_round_solve(d, dx, 0, 0.0, &lp, &err), VC_OK);
    assert_int_equal(vc_fem_round_solve(d, -dx, 0, 0.0, &lm, &err), VC_OK);
    double dLdx = (lp.L_H - lm.L_H) / (2 * dx), rel = 0.5 * 2.0 * 2.0 * dLdx;
    printf("# odd part %.4f N (Kf i %.4f N), even part %.4f N, (1/2) i^2 dL/dx %.4f N "
           "(dL/dx %.4g H/m)\n",
           odd, 2.0 * o.Kf_N_per_A, even, rel, dLdx);
    assert_true(fabs(odd / (2.0 * o.Kf_N_per_A) - 1) < 5e-3);
    assert_true(fabs(even) > 0.01 * fabs(odd)); /* a real effect here, not noise */
    assert_true(fabs(even / rel - 1) < 0.03);
    vc_design_free(&df);
}

/* Pieces that do not fit are refused: a coil deeper than the gap, a disc
 * magnet wider than the cup's inside; a flat design is not round. */
static void test_round_geometry_errors(void **state)
{
    (void)state;
    const char *deep[] = {"round.coil_depth=3.5 mm"};
    vc_design_file *df = load(deep, 1);
    vc_axi_geom g;
    vc_error err;
    assert_int_equal(vc_mesh_axi_geom_from_design(&df->d, 0.0, &g, NULL, NULL, &err), VC_ERR_INPUT);
    vc_design_free(&df);
    const char *wide[] = {"round.magnet_radius=13 mm"};
    df = load(wide, 1);
    assert_int_equal(vc_mesh_axi_geom_from_design(&df->d, 0.0, &g, NULL, NULL, &err), VC_ERR_INPUT);
    vc_design_free(&df);
    const char *flat[] = {"actuator.kind=flat"};
    df = load(flat, 1);
    assert_int_equal(vc_mesh_axi_geom_from_design(&df->d, 0.0, &g, NULL, NULL, &err), VC_ERR_INPUT);
    vc_design_free(&df);
    /* the ring variant builds and meshes */
    const char *ring[] = {"round.magnet=ring", "round.magnet_thickness=1.5 mm",
                          "round.coil_depth=1 mm"};
    df = load(ring, 3);
    assert_int_equal(vc_mesh_axi_geom_from_design(&df->d, 0.0, &g, NULL, NULL, &err), VC_OK);
    assert_true(g.piece[VC_AXI_MAGNET].region.mag_dir[0] == 1.0);
    vc_fem_round_out o;
    assert_int_equal(vc_fem_round_solve(&df->d, 0.0, 0, 1.0, &o, &err), VC_OK);
    printf("# ring variant: B_gap_mean %.4f T, Kf %.4f N/A, F(1 A) %.4f N (stress %.4f)\n",
           o.B_gap_mean_T, o.Kf_N_per_A, o.force_N, o.force_stress_N);
    assert_true(o.B_gap_mean_T > 0.1 && o.Kf_N_per_A > 0);
    assert_true(fabs(o.force_stress_N / o.force_N - 1) < 5e-3);
    vc_design_free(&df);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_vca_fem),
        cmocka_unit_test(test_round_geometry_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
