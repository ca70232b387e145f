/* test_study_fem.c - the FEM pieces a many-point study relies on (docs/study.md, "Speed"):
 * - vc_fem_actuator_in.skip: every output a skipping run computes is the same bits as
 *   the full run's (magnets only in the quarter model, as a study solves it, and the
 *   coupled half model with current), the skipped outputs are NaN, and a skipping
 *   run on the same mesh (vc_fem_actuator_resolve) is the same bits as a full one. */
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

/* The FEM inputs of the default design on the coarse mesh (fem.size_scale=2). */
static void inputs(vc_design_file **df, vc_fem_actuator_in *in, char *iron, size_t n, double pos,
                   int sym)
{
    const char *sets[] = {"fem.size_scale=2"};
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/grand_key.ini", sets, 1, df, &err) != VC_OK)
        fail_msg("%s", err.msg);
    const vc_design *d = &(*df)->d;
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    assert_int_equal(vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, &err), VC_OK);
    vc_app_fem_inputs(d, &a, in, iron, n);
    if (vc_app_mesh_geom(d, pos, sym, &in->geom, &err) != VC_OK)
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

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_skip_quarter),
        cmocka_unit_test(test_skip_coupled),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
