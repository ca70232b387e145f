/* test_device_stroke.c - the kinds' engines (vc_device_engines_of, and the features vcoil
 * run's stages pick by, which follow from them), the flat device's FEM request and stroke
 * (device.h, device_stroke.c): the request picks the half model where the quarter model's frozen
 * permeability is not valid, a stroke point re-meshed cold is the request solved alone at
 * that position (the same bits) and the sliding mesh agrees with it, the 82 % limits are
 * where the interpolated Kf is 0.82 of its largest, and the table reads back. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "core/csv.h"
#include "device/device.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

/* centred: the coil at rest at the field's centre, where the quarter model holds */
static vc_design_file *load(int centred)
{
    vc_design_file *df = NULL;
    vc_error err;
    const char *sets[2] = {"fem.size_scale=2", "coil.rest_offset=0"}; /* a reduced mesh */
    assert_int_equal(vc_design_load(DESIGN, sets, centred ? 2 : 1, &df, &err), VC_OK);
    return df;
}

static int warnings;
static void count_warning(int level, const char *msg, void *user)
{
    (void)msg;
    (void)user;
    warnings += level > 0;
}

/* grand_key's fem.symmetry is quarter and drive.current_max 2 A. */
static void test_request_model(void **state)
{
    (void)state;
    vc_design_file *df = load(1);
    vc_actuator_params p;
    vc_actuator a;
    vc_fem_actuator_in in;
    char iron[600];
    vc_error err;
    vc_device_fem_req q = {.symmetry = -1, .current_A = 1.0};
    assert_int_equal(vc_device_fem_request(&df->d, &q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(in.geom.symmetry, VC_SYM_QUARTER);
    assert_true(in.current_A == 1.0);
    q.current_A = 3.0; /* above the drive: the half model solves the coil current */
    assert_int_equal(vc_device_fem_request(&df->d, &q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(in.geom.symmetry, VC_SYM_HALF);
    q.symmetry = (int)VC_SYM_QUARTER; /* asked for: kept, with a warning */
    q.log = count_warning;
    warnings = 0;
    assert_int_equal(vc_device_fem_request(&df->d, &q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(in.geom.symmetry, VC_SYM_QUARTER);
    assert_int_equal(warnings, 1);
    q = (vc_device_fem_req){.symmetry = -1, .current_design = 1};
    assert_int_equal(vc_device_fem_request(&df->d, &q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_true(in.current_A == a.i_design_A && a.i_design_A > 0);
    vc_design_free(&df);
    df = load(0); /* coil.rest_offset auto: off the centre, the half model even at rest */
    assert_int_equal(vc_device_fem_request(&df->d, &q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(in.geom.symmetry, VC_SYM_HALF);
    vc_design_free(&df);
}

static void test_stroke(void **state)
{
    (void)state;
    vc_design_file *df = load(0);
    char csv[128];
    snprintf(csv, sizeof csv, "/tmp/vctest_devstroke_%ld.csv", (long)getpid());
    vc_device_stroke_opts so = {.fem = {.symmetry = -1}, .x_from_m = -6e-3, .x_to_m = 6e-3,
                                .steps = 5, .remesh = 1, .jobs = 1, .csv = csv};
    vc_device_stroke_result *r = malloc(sizeof *r), *s = malloc(sizeof *s);
    assert_non_null(r);
    assert_non_null(s);
    vc_error err;
    assert_int_equal(vc_device_stroke(&df->d, &so, r, &err), VC_OK);
    assert_int_equal(r->n, 5);
    /* the point at +3 mm is the half model solved alone there at the design current (the
     * grid's x, a rounding away from 3 mm) */
    vc_actuator_params p;
    vc_actuator a;
    vc_fem_actuator_in in;
    vc_fem_actuator_out out;
    char iron[600];
    vc_fem_actuator *act = NULL;
    vc_device_fem_req q = {.symmetry = (int)VC_SYM_HALF, .current_design = 1, .position_m = r->x_m[3]};
    assert_int_equal(vc_device_fem_request(&df->d, &q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_OK);
    vc_fem_actuator_free(&act);
    assert_true(fabs(r->x_m[3] - 3e-3) < 1e-15);
    assert_true(r->F_N[3] == out.force_N);
    assert_true(r->Kf_N_per_A[3] == out.force_N / in.current_A);
    assert_true(r->x_centre_m[3] == r->x_m[3] + r->rest_offset_m && r->rest_offset_m != 0);
    /* the largest Kf and the 82 % limits: Kf interpolated there is 0.82 of it */
    for (int i = 0; i < r->n; i++)
        assert_true(r->Kf_N_per_A[i] <= r->Kf_N_per_A[r->imax]);
    assert_true(isfinite(r->x_limit_lo_m)); /* Kf falls below 82 % before -6 mm */
    double lim[2] = {r->x_limit_lo_m, r->x_limit_hi_m};
    for (int k = 0; k < 2; k++) {
        if (!isfinite(lim[k]))
            continue;
        int j = 0;
        while (j + 1 < r->n && r->x_m[j + 1] < lim[k])
            j++;
        double t = (lim[k] - r->x_m[j]) / (r->x_m[j + 1] - r->x_m[j]);
        double kf = r->Kf_N_per_A[j] + t * (r->Kf_N_per_A[j + 1] - r->Kf_N_per_A[j]);
        assert_true(fabs(kf / r->Kf_N_per_A[r->imax] - 0.82) < 1e-12);
    }
    assert_true(fabs(r->loss_hi - (1 - r->Kf_N_per_A[4] / r->Kf_N_per_A[r->imax])) < 1e-15);
    /* the table reads back as the result */
    vc_csv *c = NULL;
    assert_int_equal(vc_csv_read(csv, &c, &err), VC_OK);
    assert_int_equal(c->n_rows, 5);
    int ik = vc_csv_col(c, "Kf_N_per_A"), ix = vc_csv_col(c, "x_m");
    assert_true(ik >= 0 && ix >= 0);
    for (int i = 0; i < 5; i++) {
        assert_true(vc_test_reldiff(vc_csv_at(c, i, ik), r->Kf_N_per_A[i]) < 1e-12);
        assert_true(fabs(vc_csv_at(c, i, ix) - r->x_m[i]) < 1e-15);
    }
    vc_csv_free(&c);
    unlink(csv);
    /* the sliding mesh: the same forces to the re-meshing noise */
    so.remesh = 0;
    so.csv = NULL;
    assert_int_equal(vc_device_stroke(&df->d, &so, s, &err), VC_OK);
    for (int i = 0; i < 5; i++)
        assert_true(vc_test_reldiff(s->F_N[i], r->F_N[i]) < 2e-3);
    /* bad ranges are refused */
    so.x_to_m = so.x_from_m;
    assert_int_equal(vc_device_stroke(&df->d, &so, s, &err), VC_ERR_USAGE);
    free(r);
    free(s);
    vc_design_free(&df);
}

/* Each kind's engines, and the run's features answer by them: a feature is supported
 * exactly where the kind has its engine. */
static void test_engines(void **state)
{
    (void)state;
    vc_device_engines e;
    vc_error err;
    assert_int_equal(vc_device_engines_of(VC_KIND_FLAT, &e, &err), VC_OK);
    assert_int_equal(e.fem, VC_DEVICE_FEM_PLANAR);
    assert_int_equal(e.circuit, VC_DEVICE_CIRCUIT_FLAT);
    assert_int_equal(vc_device_engines_of(VC_KIND_ROUND, &e, &err), VC_OK);
    assert_int_equal(e.fem, VC_DEVICE_FEM_AXISYMMETRIC);
    assert_int_equal(e.circuit, VC_DEVICE_CIRCUIT_DISC);
    assert_int_equal(vc_device_engines_of(99, &e, &err), VC_ERR_INPUT);
    const int kinds[2] = {VC_KIND_FLAT, VC_KIND_ROUND};
    for (int k = 0; k < 2; k++) {
        assert_int_equal(vc_device_engines_of(kinds[k], &e, &err), VC_OK);
        int planar = e.fem == VC_DEVICE_FEM_PLANAR, flat = e.circuit == VC_DEVICE_CIRCUIT_FLAT;
        assert_int_equal(vc_device_supports(kinds[k], "planar FEM", &err) == VC_OK, planar);
        assert_int_equal(vc_device_supports(kinds[k], "axisymmetric FEM", &err) == VC_OK, !planar);
        assert_int_equal(vc_device_supports(kinds[k], "flat presizing", &err) == VC_OK, flat);
        assert_int_equal(vc_device_supports(kinds[k], "analytic model", &err) == VC_OK, flat);
        assert_int_equal(vc_device_supports(kinds[k], "round presizing", &err) == VC_OK, !flat);
    }
    /* the refusal names the kind and the reason */
    assert_int_equal(vc_device_supports(VC_KIND_ROUND, "planar FEM", &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "actuator.kind = round: planar FEM is not supported: "));
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_engines),
        cmocka_unit_test(test_request_model),
        cmocka_unit_test(test_stroke),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
