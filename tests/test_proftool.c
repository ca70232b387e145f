/* test_proftool.c - the profile tools' engines (proftool/proftool.h) called directly:
 * a generated profile read back by the check (a round trip through the CSV), the paper's
 * Table 1 column and E_j by two paths, the regulation sweep's least-squares slope against
 * an independent fit of its rows, the overflow guard, and a missing file refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "proftool/proftool.h"
#include "testutil.h"

/* gen soft, then check the CSV it wrote: the summary survives the file (its numbers are
 * written with enough digits), the file named "soft" is matched to Table 1's soft
 * column, and the paper actuator's E_j is the check's E_j at the paper's R and Kf. */
static void test_gen_then_check(void **state)
{
    (void)state;
    char csv[] = "/tmp/vc_pt_softXXXXXX";
    int fd = mkstemp(csv);
    assert_true(fd >= 0);
    close(fd);
    vc_proftool_gen_opts go;
    memset(&go, 0, sizeof go);
    go.kind = VC_PROFILE_SOFT;
    vc_gen_opts_default(&go.go);
    go.out = csv;
    vc_proftool_gen_result gr;
    vc_error err;
    assert_int_equal(vc_proftool_gen(&go, &gr, &err), VC_OK);
    assert_non_null(gr.r);
    assert_true(gr.s.duration_s > 0.0 && gr.s.F_peak_N > 0.0);

    vc_proftool_check_opts co;
    vc_proftool_check_opts_default(&co);
    co.files[0] = csv;
    co.n = 1;
    co.have_ej = 1;
    vc_proftool_paper_actuator(&co.R_ohm, &co.Kf_N_per_A);
    assert_true(co.R_ohm == VC_PROFTOOL_PAPER_R_OHM && co.Kf_N_per_A == VC_PROFTOOL_PAPER_KF_N_PER_A);
    vc_proftool_check_result cr;
    assert_int_equal(vc_proftool_check(&co, &cr, &err), VC_OK);
    assert_int_equal(cr.n, 1);
    assert_true(vc_test_reldiff(cr.s[0].duration_s, gr.s.duration_s) < 1e-6);
    assert_true(vc_test_reldiff(cr.s[0].F_peak_N, gr.s.F_peak_N) < 1e-6);
    assert_true(vc_test_reldiff(cr.s[0].stroke_m, gr.s.stroke_m) < 1e-6);
    assert_non_null(cr.pc[0].name);
    assert_string_equal(cr.pc[0].name, "soft");
    assert_true(cr.pc[0].E_j_J == 0.036); /* paper Table 1 */
    /* the check's E_j at the paper's R, Kf and 70 g coil = the paper comparison's */
    assert_true(vc_test_reldiff(cr.E_j_J[0], cr.pc[0].ej_J) < 1e-12);
    /* and eq. 8: R / Kf^2 times the integral */
    assert_true(vc_test_reldiff(cr.pc[0].ej_J, 10.78 / (32.7 * 32.7) * cr.pc[0].sq_N2s) < 1e-12);
    vc_proftool_check_free(&cr);
    vc_proftool_gen_free(&gr);
    unlink(csv);
}

/* The regulation's slope against a mean-centred least-squares fit of the working rows
 * (a different formula from the engine's sums). */
static void test_regulate_slope(void **state)
{
    (void)state;
    vc_proftool_regulate_opts o = {0};
    vc_proftool_regulate_result r;
    vc_error err;
    assert_int_equal(vc_proftool_regulate(&o, &r, &err), VC_OK);
    assert_true(r.mass_kg == 0.4);
    assert_true(r.n_works >= 2);
    assert_true(r.lo_m < r.hi_m);
    double mx = 0, my = 0;
    int m = 0;
    for (int i = 0; i < VC_PROFTOOL_REGULATE_N; i++)
        if (r.rows[i].works) {
            mx += r.rows[i].shift_m;
            my += r.rows[i].d_escape_m;
            m++;
        }
    assert_int_equal(m, r.n_works);
    mx /= m;
    my /= m;
    double sxy = 0, sxx = 0;
    for (int i = 0; i < VC_PROFTOOL_REGULATE_N; i++)
        if (r.rows[i].works) {
            sxy += (r.rows[i].shift_m - mx) * (r.rows[i].d_escape_m - my);
            sxx += (r.rows[i].shift_m - mx) * (r.rows[i].shift_m - mx);
        }
    assert_true(fabs(r.slope - (-sxy / sxx)) <= 1e-9 * fmax(1.0, fabs(r.slope)));
}

static void test_nonfinite(void **state)
{
    (void)state;
    vc_profile_summary s;
    memset(&s, 0, sizeof s);
    s.duration_s = 0.1;
    s.F_peak_N = 2.0;
    s.F_act_sq_integral_N2s = 0.5;
    char why[512];
    assert_int_equal(vc_proftool_nonfinite(&s, 1, 10.0, 30.0, 10.0 / 900.0 * 0.5, why, sizeof why), 0);
    s.F_peak_N = INFINITY;
    assert_int_equal(vc_proftool_nonfinite(&s, 0, 0, 0, 0, why, sizeof why), 1);
    assert_non_null(strstr(why, "force peak"));
    s.F_peak_N = 2.0;
    /* Kf = 1e-200: R/Kf^2 overflows */
    assert_int_equal(vc_proftool_nonfinite(&s, 1, 10.0, 1e-200, INFINITY, why, sizeof why), 1);
    assert_non_null(strstr(why, "R/Kf^2 overflows"));
}

static void test_check_missing_file(void **state)
{
    (void)state;
    vc_proftool_check_opts co;
    vc_proftool_check_opts_default(&co);
    co.files[0] = "/nonexistent/vc_pt_soft.csv";
    co.n = 1;
    vc_proftool_check_result cr;
    vc_error err;
    assert_true(vc_proftool_check(&co, &cr, &err) != VC_OK);
    assert_non_null(strstr(err.file, "vc_pt_soft.csv"));
    vc_proftool_check_free(&cr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gen_then_check),
        cmocka_unit_test(test_regulate_slope),
        cmocka_unit_test(test_nonfinite),
        cmocka_unit_test(test_check_missing_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
