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
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app.h"
#include "fem/fem.h"
#include "testutil.h"
#include <cjson/cJSON.h>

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
    const char *wide[] = {"round.magnet_radius=16.5 mm"};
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

/* The stroke: 5 positions over +-5 mm at 2 A. Bl is largest near the rest
 * position and falls both ways (the coil leaves the pole face); Le at the
 * reported X_L limits, interpolated, is 10 % off Le(rest); the reluctance force
 * is (1/2) i^2 dLe/dx by construction, checked against the solves' own
 * even part at rest (test_round_vca_fem) - here its sign: Le falls with x, so
 * the force pulls the coil down; and the CSV reads back through the fit's
 * Kf(x) loader with the same Bl. */
static void test_round_stroke(void **state)
{
    (void)state;
    const char *centred[] = {"coil.rest_offset=0"}; /* -5..5 mm about the field's centre */
    vc_design_file *df = load(centred, 1);
    vc_device_stroke_opts so; /* the device's stroke itself (device_stroke.c) */
    memset(&so, 0, sizeof so);
    so.fem.current_A = 2.0;
    so.x_from_m = -5e-3;
    so.x_to_m = 5e-3;
    so.steps = 5;
    char csv[64];
    snprintf(csv, sizeof csv, "/tmp/vctest_round_%ld.csv", (long)getpid());
    so.csv = csv;
    vc_device_round_stroke_result *r = calloc(1, sizeof *r);
    vc_error err;
    if (vc_device_round_stroke(&df->d, &so, r, &err) != VC_OK)
        fail_msg("stroke: %s", err.msg);
    assert_int_equal(r->n, 5);
    assert_int_equal(r->i0, 2);
    assert_true(r->Bl_N_per_A[2] > r->Bl_N_per_A[0] && r->Bl_N_per_A[2] > r->Bl_N_per_A[4]);
    assert_true(r->Le_H[0] > r->Le_H[4]);
    for (int i = 0; i < 5; i++)
        assert_true(r->F_rel_N[i] < 0);
    for (int side = 0; side < 2; side++) {
        double x = side ? r->X_L_hi_m : r->X_L_lo_m;
        assert_false(isnan(x));
        int k = 0; /* the interval holding it */
        while (k < 3 && x > r->x_m[k + 1])
            k++;
        double t = (x - r->x_m[k]) / (r->x_m[k + 1] - r->x_m[k]);
        double le = r->Le_H[k] + t * (r->Le_H[k + 1] - r->Le_H[k]);
        printf("# X_L %s %+.3f mm: Le %.4g mH, rest %.4g mH (%.2f %%)\n", side ? "hi" : "lo",
               x * 1e3, le * 1e3, r->Le_H[2] * 1e3, 100 * (le / r->Le_H[2] - 1));
        assert_true(fabs(fabs(le / r->Le_H[2] - 1) - 0.10) < 1e-9);
    }
    int n = 0;
    double *y = NULL, *k = NULL;
    assert_int_equal(vc_ctl_load_kfx(so.csv, &n, &y, &k, &err), VC_OK);
    assert_int_equal(n, 5);
    for (int i = 0; i < 5; i++) {
        assert_true(fabs(y[i] - r->x_m[i]) < 1e-12);
        assert_true(fabs(k[i] / r->Bl_N_per_A[i] - 1) < 1e-6);
    }
    free(y);
    free(k);
    /* coil.rest_offset = auto: the key's 0..5 mm travel centred in the field (-2.5 mm),
     * so x = +2.5 mm from rest is the field's centre, Bl's peak, the same Bl as above */
    vc_design_free(&df);
    df = load(NULL, 0);
    double bl_centre = r->Bl_N_per_A[2];
    so.x_from_m = -2.5e-3;
    so.x_to_m = 7.5e-3;
    so.steps = 3;
    so.csv = NULL;
    if (vc_device_round_stroke(&df->d, &so, r, &err) != VC_OK)
        fail_msg("stroke (auto rest): %s", err.msg);
    assert_true(fabs(r->rest_offset_m + 2.5e-3) < 1e-6);
    print_message("# auto rest %+.4f mm: Bl %.4f / %.4f / %.4f N/A at -2.5 / 2.5 / 7.5 mm from rest\n",
                  r->rest_offset_m * 1e3, r->Bl_N_per_A[0], r->Bl_N_per_A[1], r->Bl_N_per_A[2]);
    assert_true(r->Bl_N_per_A[1] > r->Bl_N_per_A[0] && r->Bl_N_per_A[1] > r->Bl_N_per_A[2]);
    assert_true(fabs(r->Bl_N_per_A[1] / bl_centre - 1) < 1e-3);
    free(r);
    remove(csv);
    vc_design_free(&df);
}

/* F(i) at +1 mm over -4..4 A: the odd part (F(i) - F(-i)) / (2 i) is the
 * magnets' Bl within 1 % (the armature reaction of a few amperes is small in
 * a 4 mm pole), the even part (F(i) + F(-i)) / 2 is the reluctance force and
 * grows as i^2: 4 A against 2 A gives 4 within 10 %; F(0) = 0. */
static void test_round_current_sweep(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    const double position_m = 1e-3;
    vc_device_current_result *r = calloc(1, sizeof *r);
    vc_error err;
    if (vc_device_current_sweep(&df->d, position_m, -4.0, 4.0, 5, NULL, r, &err) != VC_OK)
        fail_msg("current sweep: %s", err.msg);
    assert_int_equal(r->n, 5);
    assert_true(r->F_N[2] == 0.0);
    double e2 = 0.5 * (r->F_N[3] + r->F_N[1]), e4 = 0.5 * (r->F_N[4] + r->F_N[0]);
    for (int k = 3; k < 5; k++) {
        double odd = 0.5 * (r->F_N[k] - r->F_N[4 - k]) / r->i_A[k];
        printf("# %g A: odd part / i %.4f N/A, Bl %.4f N/A\n", r->i_A[k], odd, r->Bl0_N_per_A);
        assert_true(fabs(odd / r->Bl0_N_per_A - 1) < 0.01);
    }
    printf("# even part %.4f N at 2 A, %.4f N at 4 A (ratio %.3f)\n", e2, e4, e4 / e2);
    assert_true(fabs(e4 / e2 / 4.0 - 1) < 0.1);
    free(r);
    vc_design_free(&df);
}

/* The command line: `vcoil fem --json` on the round design prints the planar
 * key names with the library's values (the same solve), and --current-sweep runs on a
 * flat design too (its half model). */
static void test_round_cli(void **state)
{
    (void)state;
    char *out = NULL, *er = NULL;
    assert_int_equal(vc_test_vcoil_run("fem data/designs/round_vca.ini --current 2A --json", &out,
                                       &er), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    vc_design_file *df = load(NULL, 0);
    vc_fem_round_out o;
    vc_error err;
    double z; /* the coil at rest, from the field's centre */
    assert_int_equal(vc_device_field_position(&df->d, 0.0, &z, &err), VC_OK);
    assert_int_equal(vc_fem_round_solve(&df->d, z, 0, 2.0, &o, &err), VC_OK);
    const char *keys[] = {"B_gap_mean_T", "force_N", "force_stress_N", "Kf_N_per_A", "L_H"};
    const double want[] = {o.B_gap_mean_T, o.force_N, o.force_stress_N, o.Kf_N_per_A, o.L_H};
    /* the same solve, so the same digits; under valgrind (VC_TEST_LIGHT) only this
     * process is emulated, and CGAL's interval predicates see round-to-nearest where
     * they asked for directed rounding (valgrind does not emulate it), so the two
     * meshes may differ by a vertex: mesh noise, not a different formula */
    const double tol = getenv("VC_TEST_LIGHT") ? 2e-3 : 1e-6;
    for (int k = 0; k < 5; k++) {
        double d = vc_test_reldiff(vc_test_json_num(j, keys[k]), want[k]);
        if (d >= tol)
            print_message("%s: CLI %.17g, library %.17g (rel %.3g)\n", keys[k],
                          vc_test_json_num(j, keys[k]), want[k], d);
        assert_true(d < tol);
    }
    cJSON_Delete(j);
    free(out);
    free(er);
    /* the flat kind has its own F(i) (the half model, device_current.c) */
    assert_int_equal(vc_test_vcoil_run("fem data/designs/grand_key.ini --current-sweep -1A:1A:3",
                                       &out, &er), 0);
    assert_non_null(strstr(out, "flat, half model"));
    free(out);
    free(er);
    vc_design_free(&df);
}

/* fem.outer = open on a round design: the half-circle at twice the device's
 * radius (40 mm here) with the exact exterior (fem/fem_axi_open.c) against a
 * box of 300 mm half-size (A = 0, 7.5 times farther): Bl and Le within 0.1 %
 * (measured -0.04 % and +0.03 %, the meshes differ); A = 0 on a 40 mm box
 * instead misses Le by more than 0.3 % (measured -0.6 %). */
static void test_round_open_boundary(void **state)
{
    (void)state;
    const char *open[] = {"fem.outer=open"};
    const char *big[] = {"fem.outer=box", "fem.outer_radius=300 mm"};
    const char *near[] = {"fem.outer=box", "fem.outer_radius=40 mm"};
    const char *const *sets[3] = {open, big, near};
    const int ns[3] = {1, 2, 2};
    vc_fem_round_out o[3];
    for (int k = 0; k < 3; k++) {
        vc_design_file *df = load(sets[k], ns[k]);
        vc_error err;
        vc_error_clear(&err);
        if (vc_fem_round_solve(&df->d, 0.0, 0, 0.0, &o[k], &err) != VC_OK)
            fail_msg("solve: %s", err.msg);
        vc_design_free(&df);
    }
    printf("# round_vca open (%d triangles): Bl %.5f N/A, Le %.5f mH; box 300 mm (%d): %.5f, "
           "%.5f; box 40 mm (%d): %.5f, %.5f\n",
           o[0].triangles, o[0].Kf_N_per_A, o[0].L_H * 1e3, o[1].triangles, o[1].Kf_N_per_A,
           o[1].L_H * 1e3, o[2].triangles, o[2].Kf_N_per_A, o[2].L_H * 1e3);
    assert_true(fabs(o[0].Kf_N_per_A / o[1].Kf_N_per_A - 1) < 1e-3);
    assert_true(fabs(o[0].L_H / o[1].L_H - 1) < 1e-3);
    assert_true(fabs(o[2].L_H / o[1].L_H - 1) > 3e-3);
    assert_true(o[0].triangles < o[1].triangles);
}

/* The Modelica Standard Library's moving-coil actuator (data/designs/round_msl.ini,
 * rebuilt from Magnetic.FluxTubes.Examples.MovingCoilActuator.Components.
 * PermeanceActuator's parameters with the record's steel 9SMnPb28 (1.0718, the MSL's
 * mu_r(B) approximation, data/materials/9SMnPb28.csv) and the 7 mm back plate the
 * geometry implies) against the axisymmetric FEA table the library ships in
 * ForceStrokeBehaviour (3 A; force with the non-linear stator iron, inductance with
 * mu_r = 1000). The library's x points into the stator, down here: its x is our -x,
 * and its force sign is its current's. Numbers from the table (published facts):
 * x = -4, 0, +4 mm: F 8.87294, 9.48639, 8.91839 N (non-linear iron), 9.07503, 9.65616,
 * 9.05337 N (mu_r = 1000), L 3.32, 4.86, 6.38 mH (mu_r = 1000). With the table's own
 * mu_r = 1000 both F and L must agree: F within 0.5 % (measured -0.14 .. -0.44 % over
 * the 9 rows), L within 0.6 % (-0.08 .. +0.56 %), which pins the geometry and the magnet.
 * The force with the record's curve is 1.47 .. 2.10 % low (held within 2.2 %), and the
 * cause is the curve's flat low-field part, not its saturation: the record's mu_r(B)
 * is 400 (mu_i, with c_a / c_b = 400) up to 1.3 T, and the curve's force equals the one
 * of a constant mu_r = 400 within 0.2 % (measured -0.03 .. -0.07 %); the table's
 * non-linear column is reproduced within 0.35 % by a constant mu_r of about 550, so its
 * FEA steel was more permeable than the MSL's approximation below saturation
 * (docs/round.md, "The MSL comparison"). Both must have the table's shape: F largest
 * at mid-stroke, L rising into the stator. */
static void test_round_msl(void **state)
{
    (void)state;
    vc_design_file *df = NULL, *lin = NULL, *flat = NULL;
    vc_error err;
    vc_error_clear(&err);
    const char *mu[] = {"iron.mu_r=1000"}, *mu400[] = {"iron.mu_r=400"};
    if (vc_design_load("data/designs/round_msl.ini", NULL, 0, &df, &err) != VC_OK ||
        vc_design_load("data/designs/round_msl.ini", mu, 1, &lin, &err) != VC_OK ||
        vc_design_load("data/designs/round_msl.ini", mu400, 1, &flat, &err) != VC_OK)
        fail_msg("load: %s", err.msg);
    const double x_msl[3] = {-4e-3, 0.0, 4e-3};
    const double F_msl[3] = {8.8729, 9.48639, 8.91839}, L_msl[3] = {3.32e-3, 4.86e-3, 6.38e-3};
    const double F_msl_lin[3] = {9.07503, 9.65616, 9.05337};
    double F[3], L[3];
    for (int k = 0; k < 3; k++) {
        vc_fem_round_out o, ol, oli, of;
        if (vc_fem_round_solve(&df->d, -x_msl[k], 0, 3.0, &o, &err) != VC_OK ||
            vc_fem_round_solve(&lin->d, -x_msl[k], 0, 0.0, &ol, &err) != VC_OK ||
            vc_fem_round_solve(&lin->d, -x_msl[k], 0, 3.0, &oli, &err) != VC_OK ||
            vc_fem_round_solve(&flat->d, -x_msl[k], 0, 3.0, &of, &err) != VC_OK)
            fail_msg("solve: %s", err.msg);
        F[k] = o.force_N;
        L[k] = ol.L_incremental_H;
        printf("# MSL x = %+.0f mm: F %.4f N (table %.4f, %+.2f %%; mu_r 400 %.4f, %+.3f %%), "
               "F (mu_r 1000) %.4f N (table %.4f, %+.2f %%), L (mu_r 1000) %.4f mH (table "
               "%.2f, %+.2f %%), Le with 9SMnPb28 %.4f mH\n",
               x_msl[k] * 1e3, F[k], F_msl[k], 100 * (F[k] / F_msl[k] - 1), of.force_N,
               100 * (F[k] / of.force_N - 1), oli.force_N, F_msl_lin[k],
               100 * (oli.force_N / F_msl_lin[k] - 1), L[k] * 1e3, L_msl[k] * 1e3,
               100 * (L[k] / L_msl[k] - 1), o.L_incremental_0_H * 1e3);
        assert_true(fabs(F[k] / F_msl[k] - 1) < 0.022);
        assert_true(fabs(oli.force_N / F_msl_lin[k] - 1) < 0.005);
        assert_true(fabs(L[k] / L_msl[k] - 1) < 0.006);
        assert_true(fabs(F[k] / of.force_N - 1) < 0.002);
    }
    assert_true(F[1] > F[0] && F[1] > F[2]);
    assert_true(L[0] < L[1] && L[1] < L[2]);
    vc_design_free(&df);
    vc_design_free(&lin);
    vc_design_free(&flat);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_vca_fem),
        cmocka_unit_test(test_round_msl),
        cmocka_unit_test(test_round_open_boundary),
        cmocka_unit_test(test_round_geometry_errors),
        cmocka_unit_test(test_round_stroke),
        cmocka_unit_test(test_round_current_sweep),
        cmocka_unit_test(test_round_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
