/* test_size_fem_sweep.c - the library's fem --sweep (size/size.h, size_fem_sweep.c): each
 * row is the device's request solved alone (two routes, the same bits), and for
 * iron.thickness each wall Brent's method returns gives the target share of ideal iron's
 * field when solved there, to the ratio's slope times the search's tolerance; the table
 * it writes reads back as the rows. */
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
#include "size/size.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

static vc_design_file *load(const char *set)
{
    vc_design_file *df = NULL;
    vc_error err;
    const char *sets[2] = {"fem.size_scale=2", set}; /* a reduced mesh */
    assert_int_equal(vc_design_load(DESIGN, sets, set ? 2 : 1, &df, &err), VC_OK);
    return df;
}

/* The gap field of one solve of d's request at rest. */
static double gap_field(const vc_design *d, const vc_device_fem_req *q)
{
    vc_actuator_params p;
    vc_actuator a;
    vc_fem_actuator_in in;
    vc_fem_actuator_out out;
    char iron[600];
    vc_fem_actuator *act = NULL;
    vc_error err;
    assert_int_equal(vc_device_fem_request(d, q, &p, &a, &in, iron, sizeof iron, &err), VC_OK);
    assert_int_equal(vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, &err), VC_OK);
    vc_fem_actuator_free(&act);
    return out.B_gap_mean_T;
}

static void test_iron_walls(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL);
    vc_sweep sw = {.key = "iron.thickness", .index = vc_design_find("iron", "thickness"),
                   .from = 4e-3, .to = 14e-3, .steps = 3, .unit = "mm", .unit_scale = 1e-3};
    sw.name = sw.key + 5;
    char csv[128];
    snprintf(csv, sizeof csv, "/tmp/vctest_femsweep_%ld.csv", (long)getpid());
    vc_size_fem_sweep_opts so = {.fem = {.symmetry = -1}, .sw = &sw, .set_index = 1, .csv = csv,
                                 .jobs = 1};
    vc_size_fem_sweep_result r;
    vc_error err;
    assert_int_equal(vc_size_fem_sweep(df, &so, &r, &err), VC_OK);
    assert_int_equal(r.n, 3);
    assert_true(r.have_ideal);
    /* the middle row is the request solved alone at that wall */
    vc_design_file *mid = load("iron.thickness=9mm");
    assert_true(r.rows[VC_SIZE_FEM_SWEEP_COLS + 1] == gap_field(&mid->d, &so.fem));
    vc_design_free(&mid);
    /* the table reads back as the rows */
    vc_csv *c = NULL;
    assert_int_equal(vc_csv_read(csv, &c, &err), VC_OK);
    assert_int_equal(c->n_rows, 3);
    int ib = vc_csv_col(c, "B_gap_mean_T"), ik = vc_csv_col(c, "iron_thickness_m");
    assert_true(ib >= 0 && ik >= 0);
    for (int i = 0; i < 3; i++) {
        assert_true(vc_test_reldiff(vc_csv_at(c, i, ib), r.rows[i * VC_SIZE_FEM_SWEEP_COLS + 1]) < 1e-12);
        assert_true(fabs(vc_csv_at(c, i, ik) - vc_sweep_value(&sw, i)) < 1e-15);
    }
    vc_csv_free(&c);
    unlink(csv);
    /* each converged wall gives its target when solved there: the ratio's slope (the
     * grid's steepest secant) times the tolerance bounds the miss */
    double slope = 0;
    for (int i = 0; i + 1 < r.n; i++) {
        const double *a = &r.rows[i * VC_SIZE_FEM_SWEEP_COLS], *b = a + VC_SIZE_FEM_SWEEP_COLS;
        slope = fmax(slope, fabs(b[1] - a[1]) / r.B_ideal_T / (b[0] - a[0]));
    }
    int roots = 0;
    for (int q = 0; q < 3; q++) {
        if (!isfinite(r.t_ratio_m[q]))
            continue;
        roots++;
        assert_non_null(strstr(r.ratio_ending[q], "converged"));
        char set[64];
        snprintf(set, sizeof set, "iron.thickness=%.17g", r.t_ratio_m[q]);
        vc_design_file *at = load(set);
        double ratio = gap_field(&at->d, &so.fem) / r.B_ideal_T;
        assert_true(fabs(ratio - r.ratio_target[q]) < 2 * slope * VC_SIZE_IRON_XTOL_M + 1e-4);
        vc_design_free(&at);
    }
    assert_true(roots >= 2);
    vc_size_fem_sweep_free(&r);
    vc_design_free(&df);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_iron_walls),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
