/* test_fem_inductance.c - the end-turn formula, the incremental inductance and
 * the magnets' linkage of the FEM actuator, and its inputs from a design. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fem/fem.h"

static const double PI = 3.14159265358979323846;

/* A square loop of round wire, side a, radius r (a >> r): Grover, "Inductance
 * Calculations" (1946), ch. 16 closed form L = (2 mu0 a / pi) (ln(a / r) - 0.524
 * + r / a) (the -0.524 includes the wire's internal inductance at low frequency).
 * The partial-inductance loop with the round wire's GMD r e^(-1/4) must agree
 * within 0.1 % for a / r = 100 and 1000; with the wire's radius as GMD (the
 * internal inductance forgotten) it misses by more than 2 %. */
static void test_square_loop(void **state)
{
    (void)state;
    const double ratios[] = {100, 1000};
    for (int k = 0; k < 2; k++) {
        double a = 0.1, r = a / ratios[k];
        double want = 2 * VC_FEM_MU0 * a / PI * (log(a / r) - 0.524 + r / a);
        double got = vc_fem_loop_L(a, a, r * exp(-0.25)), bad = vc_fem_loop_L(a, a, r);
        printf("# square loop a/r = %g: %.6g H, Grover %.6g H (%.4f %%)\n", ratios[k], got, want,
               100 * (got / want - 1));
        assert_true(fabs(got / want - 1) < 1e-3);
        assert_true(fabs(bad / want - 1) > 0.02);
    }
    /* a rectangle's GMD (Grover ch. 3): a square of side c has 0.44705 c */
    assert_true(fabs(vc_fem_rect_gmd(1.0, 1.0) / 0.44705 - 1) < 0.001);
}

/* The end-turn term of the nested filament winding, against what it must reduce to:
 * - a thin bundle (0.5 x 0.5 mm, every turn nearly the same loop): the single
 *   loop with the bundle's GMD, N^2 [L_loop(l, s, R) - l mu0/pi ln(s / R)] with
 *   L_loop checked against Grover above: within 1 %;
 * - filament refinement: 32 against 64 cells over the height, within 0.3 %;
 * - a long coil: the term tends to a constant (the ends), |e(1000 s) - e(100 s)|
 *   under 1 % and smaller than |e(100 s) - e(10 s)|;
 * - N^2 scaling exact; positive; and for the default coil the nesting (outer turns
 *   longer and wider) adds 15 to 35 % over the single loop. */
static void test_end_turn(void **state)
{
    (void)state;
    const double w = 3e-3, h = 19.8e-3, t = 2.1e-3, l = 0.1;
    double th = 0.5e-3, s = w + th, R = vc_fem_rect_gmd(th, th);
    double single = vc_fem_loop_L(l, s, R) - l * VC_FEM_MU0 / PI * log(s / R);
    double thin = vc_fem_end_turn_L(1, l, w, th, th);
    printf("# thin bundle: end term %.6g H, single loop %.6g H (%.3f %%)\n", thin, single,
           100 * (thin / single - 1));
    assert_true(fabs(thin / single - 1) < 0.01);
    double e32 = vc_fem_end_turn_L_n(1, l, w, h, t, 32), e64 = vc_fem_end_turn_L_n(1, l, w, h, t, 64);
    printf("# default coil per turn^2: %.6g H (32 cells), %.6g H (64)\n", e32, e64);
    assert_true(fabs(e32 / e64 - 1) < 3e-3);
    assert_true(vc_fem_end_turn_L(1, l, w, h, t) == e32);
    double S = w + h, Rb = vc_fem_rect_gmd(h, t);
    double one = vc_fem_loop_L(l, S, Rb) - l * VC_FEM_MU0 / PI * log(S / Rb);
    printf("# nesting adds %.1f %% to the single loop's %.6g H\n", 100 * (e32 / one - 1), one);
    assert_true(e32 / one > 1.15 && e32 / one < 1.35);
    double e1 = vc_fem_end_turn_L(1, 10 * S, w, h, t), e2 = vc_fem_end_turn_L(1, 100 * S, w, h, t);
    double e3 = vc_fem_end_turn_L(1, 1000 * S, w, h, t);
    printf("# per turn^2 at l = 10, 100, 1000 s: %.6g, %.6g, %.6g H\n", e1, e2, e3);
    assert_true(fabs(e3 / e2 - 1) < 0.01);
    assert_true(fabs(e3 - e2) < fabs(e2 - e1));
    double eN = vc_fem_end_turn_L(218, l, w, h, t);
    assert_true(eN > 0 && fabs(eN / e32 - 218.0 * 218.0) < 1e-9 * 218.0 * 218.0);
}

static void coarse(vc_fem_actuator_in *in)
{
    vc_fem_actuator_in_default(in);
    in->mesh.size_scale = 2.0;
    in->nested = 0;
}

static void solve(const vc_fem_actuator_in *in, vc_fem_actuator_out *out)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_fem_actuator_solve(in, out, NULL, NULL, NULL, &err) != VC_OK)
        fail_msg("actuator: %s", err.msg);
}

/* dpsi/di at the operating point against a central difference of the flux
 * linkage of two coupled nonlinear solves at I0 -+ 0.05 A (half model, 4 mm
 * iron, which saturates): the tangent solve must agree within 0.2 % (the
 * difference's truncation error is O(dI^2)), while the frozen secant L differs
 * by more than 1 % there. The quarter model's tangent solve about the magnets'
 * field (I0 = 0, A = 0 on y = 0) must agree with the half model's difference
 * about 0 within 0.5 % (another mesh). With ideal-ish thick iron the two
 * definitions must come together (within 0.5 %). */
static void test_incremental_vs_difference(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    coarse(&in);
    in.geom.iron_thickness = 4e-3;
    in.geom.symmetry = VC_SYM_HALF;
    const double I0[2] = {1.0, 0.0}, dI = 0.05;
    double inc_half0 = 0;
    for (int k = 0; k < 2; k++) {
        vc_fem_actuator_out o, lo, hi;
        in.current_A = I0[k];
        solve(&in, &o);
        in.current_A = I0[k] - dI;
        solve(&in, &lo);
        in.current_A = I0[k] + dI;
        solve(&in, &hi);
        double fd = (hi.flux_linkage_Wb - lo.flux_linkage_Wb) / (2 * dI);
        printf("# I0 %.2f A: L_inc %.6g H, difference %.6g H (%.4f %%), secant %.6g H\n", I0[k],
               o.L_incremental_H, fd, 100 * (o.L_incremental_H / fd - 1), o.L_H);
        assert_true(fabs(o.L_incremental_H / fd - 1) < 2e-3);
        assert_true(fabs(o.L_H / fd - 1) > 0.01);
        if (k == 1)
            inc_half0 = fd;
    }
    vc_fem_actuator_out q;
    in.geom.symmetry = VC_SYM_QUARTER;
    in.current_A = 0;
    solve(&in, &q);
    printf("# quarter: L_inc %.6g H against the half model's difference %.6g H\n",
           q.L_incremental_H, inc_half0);
    assert_true(fabs(q.L_incremental_H / inc_half0 - 1) < 5e-3);
    in.geom.iron_thickness = 20e-3;
    solve(&in, &q);
    assert_true(fabs(q.L_incremental_H / q.L_H - 1) < 5e-3);
    /* the totals add the same end-turn term */
    assert_true(fabs(q.L_total_H - q.L_H - q.L_end_H) < 1e-15);
    assert_true(fabs(q.L_incremental_total_H - q.L_incremental_H - q.L_end_H) < 1e-15);
    assert_true(q.L_end_H > 0 && q.L_end_H < 0.2 * q.L_H);
}

/* The magnets' linkage on the half model's CGAL mesh (not mirror-symmetric):
 * computed in the coupled run by a magnets-only solve, it must equal the
 * linkage of a run without current (the same field, solved separately) to the
 * solver tolerance, be small against the coil's linkage (under 1 %), and be
 * subtracted: flux_linkage_coil_Wb = flux_linkage_Wb - flux_linkage_magnet_Wb.
 * The quarter model has none by construction. */
static void test_magnet_linkage(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    coarse(&in);
    in.geom.symmetry = VC_SYM_HALF;
    vc_fem_actuator_out o0, o1;
    solve(&in, &o0);
    in.current_A = 1.0;
    solve(&in, &o1);
    printf("# magnets' linkage %.6g Wb (no current) %.6g Wb (coupled run), coil's %.6g Wb\n",
           o0.flux_linkage_magnet_Wb, o1.flux_linkage_magnet_Wb, o1.flux_linkage_coil_Wb);
    assert_true(o0.flux_linkage_magnet_Wb != 0.0);
    assert_true(fabs(o1.flux_linkage_magnet_Wb - o0.flux_linkage_magnet_Wb) <
                1e-6 * fabs(o0.flux_linkage_magnet_Wb));
    assert_true(fabs(o1.flux_linkage_magnet_Wb) < 0.01 * fabs(o1.flux_linkage_coil_Wb));
    assert_true(o1.flux_linkage_coil_Wb == o1.flux_linkage_Wb - o1.flux_linkage_magnet_Wb);
    in.geom.symmetry = VC_SYM_QUARTER;
    in.current_A = 0;
    solve(&in, &o0);
    assert_true(o0.flux_linkage_magnet_Wb == 0.0);
}

/* The FEM inputs of the shipped design: the geometry is vc_mesh_geom_from_design's
 * (byte for byte), N = 218 (coil.turns), the design current j_design h_b l_b / N =
 * 5 A/mm2 x 19.8 x 2.1 mm2 / 218 (the bundle's current density), l = 100 mm, the
 * open boundary of fem.outer = open (box when the design says so), the B-H path from iron.material; a buffer too
 * short for the path is refused, an explicit current is taken as given. */
static void test_inputs_from_design(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    vc_fem_design_opts o;
    vc_fem_design_opts_default(&o);
    assert_int_equal(o.symmetry, -1);
    o.current_design = 1;
    char iron[64];
    vc_fem_actuator_in in;
    assert_int_equal(vc_fem_actuator_in_from_design(&df->d, &o, &in, iron, sizeof iron, &err),
                     VC_OK);
    vc_mesh_geom g;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 0.0, -1, &g, &err), VC_OK);
    assert_memory_equal(&in.geom, &g, sizeof g);
    assert_string_equal(in.iron_path, "data/materials/1010.csv");
    assert_ptr_equal(in.iron_path, iron);
    assert_true(in.turns == 218 && in.length_m == 0.1 && in.open_boundary == 1);
    df->d.fem.outer = VC_OUTER_BOX;
    assert_int_equal(vc_fem_actuator_in_from_design(&df->d, &o, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(in.open_boundary, 0);
    df->d.fem.outer = VC_OUTER_OPEN;
    assert_true(fabs(in.current_A - 5e6 * 19.8e-3 * 2.1e-3 / 218) < 1e-12);
    assert_true(fabs(in.solve.rtol - 1e-10) < 1e-22);
    o.current_design = 0;
    o.current_A = 2.0;
    o.symmetry = VC_SYM_HALF;
    o.position_m = 1e-3;
    assert_int_equal(vc_fem_actuator_in_from_design(&df->d, &o, &in, iron, sizeof iron, &err),
                     VC_OK);
    assert_true(in.current_A == 2.0 && in.geom.symmetry == VC_SYM_HALF && in.geom.position == 1e-3);
    assert_int_equal(vc_fem_actuator_in_from_design(&df->d, &o, &in, iron, 10, &err), VC_ERR_INPUT);
    df->d.key.width_m = 4e-3; /* no room for the magnets */
    assert_int_equal(vc_fem_actuator_in_from_design(&df->d, &o, &in, iron, sizeof iron, &err),
                     VC_ERR_INPUT);
    vc_design_free(&df);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_square_loop),
        cmocka_unit_test(test_end_turn),
        cmocka_unit_test(test_incremental_vs_difference),
        cmocka_unit_test(test_magnet_linkage),
        cmocka_unit_test(test_inputs_from_design),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
