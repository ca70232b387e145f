/* test_study_fem.c - the FEM pieces a many-point study relies on (docs/study.md, "Speed"):
 * - vc_fem_actuator_in.skip: every output a skipping run computes is the same bits as
 *   the full run's (magnets only in the quarter model, as a study solves it, and the
 *   coupled half model with current), the skipped outputs are NaN, and a skipping
 *   run on the same mesh (vc_fem_actuator_resolve) is the same bits as a full one;
 * - vc_fem_rect_integral_B on a field with a closed form: A = a x + b y gives
 *   B = (b, -a) everywhere, so the integral over any rectangle is B times the part of
 *   it the mesh covers; over a bundle's rectangle it is the region's mean times area;
 * - Kf at the stroke end from the field at rest (vc_study_kf_displaced) against the
 *   independent solve with the coil moved there (half model): equal within the
 *   discretisation; at s = 0 it is the solve's own Kf;
 * - vc_fem_actuator_in.start: Newton from a nearby design's solution reaches the same
 *   field (within the Newton tolerance) in fewer steps. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "study/study_int.h"

/* The FEM inputs of the default design on the coarse mesh (fem.size_scale=2). */
static void inputs(vc_design_file **df, vc_fem_actuator_in *in, char *iron, size_t n, double pos,
                   int sym)
{
    /* the coil at the field's centre at rest (the quarter model's, the study's mirrors) */
    const char *sets[] = {"fem.size_scale=2", "coil.rest_offset=0"};
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/grand_key.ini", sets, 2, df, &err) != VC_OK)
        fail_msg("%s", err.msg);
    const vc_design *d = &(*df)->d;
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    assert_int_equal(vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, &err), VC_OK);
    vc_device_fem_inputs(d, &a, in, iron, n);
    if (vc_device_mesh_geom(d, pos, sym, &in->geom, &err) != VC_OK)
        fail_msg("%s", err.msg);
}

static void same_bits(double a, double b, const char *what)
{
    if (memcmp(&a, &b, sizeof a) != 0)
        fail_msg("%s: %.17g (skipping) != %.17g (full)", what, a, b);
}

static void test_skip_quarter(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_fem_actuator_in in;
    char iron[600];
    inputs(&df, &in, iron, sizeof iron, 0, -1);
    in.current_A = 0;
    vc_fem_actuator_out full, part, full2, part2;
    vc_fem_actuator *af = NULL, *ap = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_fem_actuator_solve(&in, &full, &af, NULL, NULL, &err), VC_OK);
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL | VC_FEM_SKIP_LINKAGE;
    assert_int_equal(vc_fem_actuator_solve(&in, &part, &ap, NULL, NULL, &err), VC_OK);
    assert_int_equal(full.mirror, 4);
    same_bits(part.B_gap_mean_T, full.B_gap_mean_T, "B_gap_mean_T");
    same_bits(part.B_gap_center_T, full.B_gap_center_T, "B_gap_center_T");
    same_bits(part.Kf_N_per_A, full.Kf_N_per_A, "Kf_N_per_A");
    same_bits(part.key[0].Kf_N_per_A, full.key[0].Kf_N_per_A, "key[0].Kf_N_per_A");
    same_bits(part.L_H, full.L_H, "L_H");
    same_bits(part.L_total_H, full.L_total_H, "L_total_H");
    same_bits(part.residual, full.residual, "residual");
    assert_int_equal(part.newton_iterations, full.newton_iterations);
    assert_true(isnan(part.B_iron_max_T) && isnan(part.B_wall_mid_T));
    assert_true(isnan(part.Kf_stress_N_per_A) && isnan(part.L_incremental_H));
    assert_true(isfinite(full.Kf_stress_N_per_A) && isfinite(full.L_incremental_H));
    /* a material-only point on the same mesh: the same bits skipping or not */
    in.Br_T = 1.28;
    in.skip = 0;
    assert_int_equal(vc_fem_actuator_resolve(af, &in, &full2, NULL, NULL, &err), VC_OK);
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL | VC_FEM_SKIP_LINKAGE;
    assert_int_equal(vc_fem_actuator_resolve(ap, &in, &part2, NULL, NULL, &err), VC_OK);
    same_bits(part2.Kf_N_per_A, full2.Kf_N_per_A, "resolved Kf_N_per_A");
    same_bits(part2.L_H, full2.L_H, "resolved L_H");
    assert_true(part2.Kf_N_per_A < part.Kf_N_per_A); /* Br went down */
    /* and without the coil's field: no L */
    in.skip |= VC_FEM_SKIP_L;
    assert_int_equal(vc_fem_actuator_resolve(ap, &in, &part2, NULL, NULL, &err), VC_OK);
    same_bits(part2.Kf_N_per_A, full2.Kf_N_per_A, "resolved Kf_N_per_A without L");
    assert_true(isnan(part2.L_H) && isnan(part2.L_total_H));
    vc_fem_actuator_free(&af);
    vc_fem_actuator_free(&ap);
    vc_design_free(&df);
}

/* The coupled half model at the design current, 4 mm up the stroke: the Lorentz force
 * and the per-key Kf are the same bits with every post-processing step skipped. */
static void test_skip_coupled(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_fem_actuator_in in;
    char iron[600];
    inputs(&df, &in, iron, sizeof iron, 4e-3, (int)VC_SYM_HALF);
    in.current_A = 1.5;
    vc_fem_actuator_out full, part;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_fem_actuator_solve(&in, &full, NULL, NULL, NULL, &err), VC_OK);
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL |
              VC_FEM_SKIP_LINKAGE;
    assert_int_equal(vc_fem_actuator_solve(&in, &part, NULL, NULL, NULL, &err), VC_OK);
    assert_int_equal(full.mirror, 2);
    same_bits(part.Kf_lorentz_N_per_A, full.Kf_lorentz_N_per_A, "Kf_lorentz_N_per_A");
    same_bits(part.force_N, full.force_N, "force_N");
    same_bits(part.key[0].Kf_N_per_A, full.key[0].Kf_N_per_A, "key[0].Kf_N_per_A");
    same_bits(part.B_gap_mean_T, full.B_gap_mean_T, "B_gap_mean_T");
    same_bits(part.flux_linkage_Wb, full.flux_linkage_Wb, "flux_linkage_Wb");
    assert_true(isnan(part.Kf_stress_N_per_A) && isnan(part.L_H) && isnan(part.flux_linkage_magnet_Wb));
    /* the full run's stress force is the Lorentz force within the discretisation */
    assert_true(fabs(full.Kf_stress_N_per_A / full.Kf_lorentz_N_per_A - 1) < 0.02);
    vc_design_free(&df);
}

/* A = a x + b y: B = curl A = (dA/dy, -dA/dx) = (b, -a), exact on P1 elements. */
static void test_rect_integral(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_fem_actuator_in in;
    char iron[600];
    inputs(&df, &in, iron, sizeof iron, 0, -1);
    vc_fem_actuator_out out;
    vc_fem_actuator *act = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_OK);
    vc_fem *f = vc_fem_actuator_engine(act);
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    /* over the upper bundle's region: its mean B times its area */
    const vc_layout_piece *up = vc_mesh_layout_find(vc_fem_actuator_layout(act), VC_ROLE_COIL_UPPER, 0);
    assert_non_null(up);
    double Bm[2], ar, I[2], ai;
    vc_fem_region_mean_B(f, up->region, Bm, &ar);
    double r_up[4] = {0, up->rect_m[1], up->rect_m[2], up->rect_m[3]}; /* x >= 0 in the quarter */
    assert_int_equal(vc_fem_rect_integral_B(f, r_up, I, &ai, &err), VC_OK);
    assert_true(fabs(ai / ar - 1) < 1e-12);
    assert_true(fabs(I[0] / (Bm[0] * ar) - 1) < 1e-12);
    /* the linear potential */
    double a = 0.3, b = -0.7; /* T */
    double *A = malloc((size_t)m->n_nodes * sizeof *A);
    assert_non_null(A);
    for (int i = 0; i < m->n_nodes; i++)
        A[i] = a * m->xy[2 * i] + b * m->xy[2 * i + 1];
    assert_int_equal(vc_fem_set_potential(f, A, &err), VC_OK);
    free(A);
    /* a rectangle across many elements and region boundaries, inside the domain */
    double r1[4] = {0.37e-3, 2.1e-3, 9.3e-3, 17.9e-3}, area1 = (9.3e-3 - 0.37e-3) * (17.9e-3 - 2.1e-3);
    assert_int_equal(vc_fem_rect_integral_B(f, r1, I, &ai, &err), VC_OK);
    assert_true(fabs(ai / area1 - 1) < 1e-12);
    assert_true(fabs(I[0] / (b * area1) - 1) < 1e-12 && fabs(I[1] / (-a * area1) - 1) < 1e-12);
    /* half of it left of x = 0 (outside the quarter model): only the covered half counts */
    double r2[4] = {-5e-3, 2e-3, 5e-3, 4e-3};
    assert_int_equal(vc_fem_rect_integral_B(f, r2, I, &ai, &err), VC_OK);
    assert_true(fabs(ai / (5e-3 * 2e-3) - 1) < 1e-12);
    assert_true(fabs(I[0] / (b * 5e-3 * 2e-3) - 1) < 1e-12);
    vc_fem_actuator_free(&act);
    vc_design_free(&df);
}

/* Kf 8 mm up the stroke: from the quarter model's field at rest and from the half model
 * at rest (mirrors in x only), against the half model solved with the coil there. */
static void test_kf_displaced(void **state)
{
    (void)state;
    vc_error err;
    vc_error_clear(&err);
    double kf_end[2];
    for (int k = 0; k < 2; k++) {
        vc_design_file *df = NULL;
        vc_fem_actuator_in in;
        char iron[600];
        inputs(&df, &in, iron, sizeof iron, 0, k ? (int)VC_SYM_HALF : -1);
        in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL;
        vc_fem_actuator_out out;
        vc_fem_actuator *act = NULL;
        assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_OK);
        double k0;
        assert_int_equal(vc_study_kf_displaced(act, &in, 0, &k0, &err), VC_OK);
        if (k == 0) /* the quarter model's Kf is 2 N l B_gap_mean: the same integral */
            assert_true(fabs(k0 / out.Kf_N_per_A - 1) < 1e-12);
        else /* the upper and lower bundles of a mesh not mirrored in y */
            assert_true(fabs(k0 / out.Kf_N_per_A - 1) < 1e-4);
        assert_int_equal(vc_study_kf_displaced(act, &in, 8e-3, &kf_end[k], &err), VC_OK);
        vc_fem_actuator_free(&act);
        vc_design_free(&df);
    }
    vc_design_file *df = NULL;
    vc_fem_actuator_in in;
    char iron[600];
    inputs(&df, &in, iron, sizeof iron, 8e-3, (int)VC_SYM_HALF);
    vc_fem_actuator_out out;
    assert_int_equal(vc_fem_actuator_solve(&in, &out, NULL, NULL, NULL, &err), VC_OK);
    double want = out.key[0].Kf_N_per_A; /* about 18.5 N/A, half the centre's */
    assert_true(want > 15 && want < 22);
    for (int k = 0; k < 2; k++)
        if (fabs(kf_end[k] / want - 1) > 3e-4)
            fail_msg("Kf at 8 mm: %.9g from the field at rest (%s), %.9g solved there", kf_end[k],
                     k ? "half" : "quarter", want);
    vc_design_free(&df);
}

/* With the coil resting off the field's centre (grand_key: coil.rest_offset = auto, 2.5 mm)
 * Kf is not even about rest: the study integrates both ends, and each matches the half
 * model solved with the coil there (the key down, +4 mm, ends 1.5 mm past the centre; up,
 * -4 mm, 6.5 mm from it). */
static void test_kf_displaced_off_centre(void **state)
{
    (void)state;
    vc_error err;
    vc_error_clear(&err);
    const char *sets[] = {"fem.size_scale=2"};
    vc_design_file *df = NULL;
    if (vc_design_load("data/designs/grand_key.ini", sets, 1, &df, &err) != VC_OK)
        fail_msg("%s", err.msg);
    const vc_design *d = &df->d;
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    assert_int_equal(vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, &err), VC_OK);
    const double s[2] = {4e-3, -4e-3};
    double kf_int[2], kf_fem[2];
    for (int k = -1; k < 2; k++) {
        vc_fem_actuator_in in;
        char iron[600];
        vc_device_fem_inputs(d, &a, &in, iron, sizeof iron);
        in.current_A = 0;
        if (vc_device_mesh_geom(d, k < 0 ? 0.0 : s[k], (int)VC_SYM_HALF, &in.geom, &err) != VC_OK)
            fail_msg("%s", err.msg);
        vc_fem_actuator_out out;
        vc_fem_actuator *act = NULL;
        assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_OK);
        if (k < 0)
            for (int q = 0; q < 2; q++)
                assert_int_equal(vc_study_kf_displaced(act, &in, s[q], &kf_int[q], &err), VC_OK);
        else
            kf_fem[k] = out.key[0].Kf_N_per_A;
        vc_fem_actuator_free(&act);
    }
    printf("# off the centre: Kf at +4 / -4 mm from rest %.6g / %.6g N/A from the field at rest, "
           "%.6g / %.6g solved there\n", kf_int[0], kf_int[1], kf_fem[0], kf_fem[1]);
    /* two meshes (measured 1.2e-4 / 4.1e-4), against ends 44 % apart */
    for (int q = 0; q < 2; q++)
        assert_true(fabs(kf_int[q] / kf_fem[q] - 1) < 1e-3);
    assert_true(kf_int[0] / kf_int[1] > 1.05); /* the key-down end is nearer the centre */
    vc_design_free(&df);
}

/* A design 0.1 mm off in clearance, Newton from the nominal solution. */
static void test_start(void **state)
{
    (void)state;
    vc_design_file *df = NULL, *df2 = NULL;
    vc_fem_actuator_in in, in2;
    char iron[600], iron2[600];
    inputs(&df, &in, iron, sizeof iron, 0, -1);
    vc_fem_actuator_out out, cold, warm;
    vc_fem_actuator *act = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_OK);
    const char *sets[] = {"fem.size_scale=2", "coil.clearance=1.1 mm", "coil.rest_offset=0"};
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 3, &df2, &err), VC_OK);
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_actuator_params_from_design(&df2->d, &p, &hb, &lb);
    assert_int_equal(vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, &err), VC_OK);
    vc_device_fem_inputs(&df2->d, &a, &in2, iron2, sizeof iron2);
    assert_int_equal(vc_device_mesh_geom(&df2->d, 0, -1, &in2.geom, &err), VC_OK);
    assert_int_equal(vc_fem_actuator_solve(&in2, &cold, NULL, NULL, NULL, &err), VC_OK);
    in2.start = vc_fem_actuator_engine(act);
    assert_int_equal(vc_fem_actuator_solve(&in2, &warm, NULL, NULL, NULL, &err), VC_OK);
    assert_true(warm.newton_iterations < cold.newton_iterations);
    assert_true(fabs(warm.Kf_N_per_A / cold.Kf_N_per_A - 1) < 1e-9);
    assert_true(fabs(warm.L_H / cold.L_H - 1) < 1e-9);
    assert_true(fabs(cold.Kf_N_per_A / out.Kf_N_per_A - 1) > 1e-3); /* a different design */
    vc_fem_actuator_free(&act);
    vc_design_free(&df);
    vc_design_free(&df2);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_skip_quarter),
        cmocka_unit_test(test_skip_coupled),
        cmocka_unit_test(test_rect_integral),
        cmocka_unit_test(test_kf_displaced),
        cmocka_unit_test(test_kf_displaced_off_centre),
        cmocka_unit_test(test_start),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
