/* test_cli_app.c - the application layer below the CLI: what a sweep varies in memory
 * equals the same value given as --set to a fresh load, a stroke point equals the
 * single solve at that position, and bad values are rejected with the override's
 * position. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "app/app.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

static vc_design_file *load(const char *set)
{
    vc_design_file *df = NULL;
    vc_error err;
    const char *sets[1] = {set};
    assert_int_equal(vc_design_load(DESIGN, sets, set ? 1 : 0, &df, &err), VC_OK);
    return df;
}

/* The in-memory override is the --set override: the model agrees to the last bit. */
static void test_set_value_is_set(void **state)
{
    (void)state;
    vc_design_file *a = load(NULL), *b = load("coil.turns=150");
    vc_error err;
    int idx = vc_design_find("coil", "turns");
    assert_true(idx >= 0);
    assert_int_equal(vc_design_set_value(a, idx, 150, 1, &err), VC_OK);
    vc_app_model_result ma, mb;
    assert_int_equal(vc_app_model(&a->d, NULL, &ma, &err), VC_OK);
    assert_int_equal(vc_app_model(&b->d, NULL, &mb, &err), VC_OK);
    assert_true(ma.a.N == 150);
    assert_true(ma.a.Kf_N_per_A == mb.a.Kf_N_per_A);
    assert_true(ma.a.R_ohm == mb.a.R_ohm);
    /* 218 turns (the file) would give another Kf: the override took */
    vc_design_file *c = load(NULL);
    vc_app_model_result mc;
    assert_int_equal(vc_app_model(&c->d, NULL, &mc, &err), VC_OK);
    assert_true(fabs(mc.a.Kf_N_per_A / ma.a.Kf_N_per_A - 218.0 / 150.0) < 1e-12);
    /* a value outside the schema's range is refused, naming the override */
    int w = vc_design_find("key", "width");
    assert_int_not_equal(vc_design_set_value(a, w, -1.0, 3, &err), VC_OK);
    assert_string_equal(err.file, "--set");
    assert_int_equal(err.line, 3);
    vc_design_free(&a);
    vc_design_free(&b);
    vc_design_free(&c);
}

/* Two sweep points equal two fresh single solves with the value as --set. */
static void test_fem_sweep_in_memory(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL);
    vc_sweep sw = {.key = "iron.thickness", .index = vc_design_find("iron", "thickness"),
                       .from = 4e-3, .to = 8e-3, .steps = 2, .unit = "mm", .unit_scale = 1e-3};
    sw.name = sw.key + 5;
    vc_app_fem_sweep_opts so = {.sw = &sw, .set_index = 1};
    vc_app_fem_opts_default(&so.fem);
    vc_size_fem_sweep_result r;
    vc_error err;
    assert_int_equal(vc_app_fem_sweep(df, &so, &r, &err), VC_OK);
    assert_int_equal(r.n, 2);
    static const char *const sets[2] = {"iron.thickness=4mm", "iron.thickness=8mm"};
    for (int i = 0; i < 2; i++) {
        vc_design_file *one = load(sets[i]);
        vc_app_fem_opts fo;
        vc_app_fem_opts_default(&fo);
        vc_app_fem_result f;
        assert_int_equal(vc_app_fem(&one->d, &fo, &f, &err), VC_OK);
        const double *row = &r.rows[i * VC_SIZE_FEM_SWEEP_COLS];
        assert_true(row[0] == sw.from + (sw.to - sw.from) * i);
        assert_true(row[1] == f.out.B_gap_mean_T);
        assert_true(row[6] == f.out.Kf_N_per_A);
        vc_design_free(&one);
    }
    /* thicker iron saturates less: a larger gap field */
    assert_true(r.rows[VC_SIZE_FEM_SWEEP_COLS + 1] > r.rows[1]);
    vc_size_fem_sweep_free(&r);
    vc_design_free(&df);
}

/* The centre of a stroke re-meshed per position (--remesh) is the half-model solve at
 * rest with the design current; on the sliding mesh it agrees within 0.05 %. */
static void test_stroke_centre(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL);
    vc_app_stroke_opts so = {.x_from_m = -2e-3, .x_to_m = 2e-3, .steps = 3, .remesh = 1};
    vc_app_fem_opts_default(&so.fem);
    vc_device_stroke_result *r = malloc(sizeof *r);
    assert_non_null(r);
    vc_error err;
    assert_int_equal(vc_app_stroke(&df->d, &so, r, &err), VC_OK);
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    fo.symmetry = (int)VC_SYM_HALF;
    fo.current_design = 1;
    vc_app_fem_result f;
    assert_int_equal(vc_app_fem(&df->d, &fo, &f, &err), VC_OK);
    assert_true(r->x_m[1] == 0.0);
    assert_true(r->i_A[1] == f.in.current_A && f.in.current_A > 0);
    assert_true(r->F_N[1] == f.out.force_N);
    assert_true(r->Kf_N_per_A[1] == f.out.force_N / f.in.current_A);
    assert_true(fabs(r->loss_lo - (1 - r->Kf_N_per_A[0] / r->Kf_N_per_A[r->imax])) < 1e-15);
    so.remesh = 0;
    assert_int_equal(vc_app_stroke(&df->d, &so, r, &err), VC_OK);
    assert_true(fabs(r->F_N[1] / f.out.force_N - 1) < 5e-4);
    /* too few steps are refused */
    so.steps = 1;
    assert_int_equal(vc_app_stroke(&df->d, &so, r, &err), VC_ERR_USAGE);
    free(r);
    vc_design_free(&df);
}

/* The sized design carries the optimum and the wire choice: its analytic model has the
 * chosen turns and the wire choice's R and Kf (computed there from the same geometry). */
static void test_size_design(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL);
    vc_app_size_opts so = {.profiles = {"soft"}, .n_profiles = 1, .optimizer = 1};
    vc_size_result *r = malloc(sizeof *r);
    assert_non_null(r);
    vc_error err;
    assert_int_equal(vc_app_size(df, &so, r, &err), VC_OK);
    assert_true(r->complete && !r->infeasible);
    assert_int_equal(r->n_runs, 1);
    vc_design sized;
    assert_int_equal(vc_size_design(&df->d, r, &sized, &err), VC_OK);
    assert_true(sized.coil.height_m == r->best->pt.h_b_m);
    assert_int_equal(sized.coil.turns, r->wire.N);
    vc_app_model_result m;
    assert_int_equal(vc_app_model(&sized, NULL, &m, &err), VC_OK);
    assert_true(m.a.N == r->wire.N);
    assert_true(vc_test_reldiff(m.a.R_ohm, r->wire.R_ohm) < 1e-9);
    assert_true(vc_test_reldiff(m.a.Kf_N_per_A, r->wire.Kf_N_per_A) < 1e-9);
    /* an incomplete sizing has no design */
    r->complete = 0;
    assert_int_equal(vc_size_design(&df->d, r, &sized, &err), VC_ERR_CHECK);
    vc_size_free(r);
    free(r);
    vc_design_free(&df);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_set_value_is_set),
        cmocka_unit_test(test_fem_sweep_in_memory),
        cmocka_unit_test(test_stroke_centre),
        cmocka_unit_test(test_size_design),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
