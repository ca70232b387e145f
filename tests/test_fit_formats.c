/* test_fit_formats.c - bench records as instruments write them: each layout of
 * data/bench/layouts/ (tests/tools/bench_layouts.py) fits exactly like the canonical
 * record it was made from, column mapping and unit scaling, and the messages of a
 * refused record. */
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

#include "core/csv.h"
#include "fit/fit.h"
#include "testutil.h"

static vc_fit_result *fit_file(vc_fit_kind k, const char *path, const char *columns, char sep)
{
    vc_fit_record_opts ro = {.sep = sep, .columns = columns};
    vc_csv *c = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_fit_record_read(k, path, &ro, &c, &err) != VC_OK)
        fail_msg("%s: %s:%d: %s", path, err.file, err.line, err.msg);
    vc_fit_data d;
    double *tbuf = NULL;
    assert_int_equal(vc_fit_data_from_csv(k, c, &d, &tbuf, &err), VC_OK);
    vc_fit_options o;
    vc_fit_options_default(&o);
    vc_fit_result *r = NULL;
    if (vc_fit_run(k, &d, &o, &r, &err) != VC_OK)
        fail_msg("%s: %s", path, err.msg);
    free(tbuf);
    vc_csv_free(&c);
    return r;
}

/* Every parameter and its interval agree to rounding of the rewritten numbers (17
 * digits, mA and mm scaled back), and so do the points used and the outliers. */
static void same_fit(vc_fit_kind k, const char *canon, const char *layout, const char *columns)
{
    vc_fit_result *a = fit_file(k, canon, NULL, 0);
    vc_fit_result *b = fit_file(k, layout, columns, 0);
    assert_int_equal(a->n_params, b->n_params);
    assert_int_equal(a->n_points, b->n_points);
    assert_int_equal(a->n_outliers, b->n_outliers);
    for (int i = 0; i < a->n_params; i++) {
        assert_string_equal(a->param[i].name, b->param[i].name);
        double scale = fmax(fabs(a->param[i].value), a->param[i].se);
        if (fabs(a->param[i].value - b->param[i].value) > 1e-9 * scale ||
            fabs(a->param[i].hi - b->param[i].hi) > 1e-9 * (scale + fabs(a->param[i].hi)))
            fail_msg("%s %s: %.17g against %.17g from %s", layout, a->param[i].name,
                     b->param[i].value, a->param[i].value, canon);
    }
    /* the outliers are the same rows: the source lines shift by the files' headers */
    int shift = b->n_outliers > 0 ? b->outlier_line[0] - a->outlier_line[0] : 0;
    for (int i = 0; i < a->n_outliers; i++)
        assert_int_equal(b->outlier_line[i] - a->outlier_line[i], shift);
    vc_fit_result_free(&a);
    vc_fit_result_free(&b);
}

static void test_excel_semicolon_decimal_comma(void **state)
{
    (void)state;
    /* BOM, CRLF, quoted "Current (mA)" mapped with the unit in the name */
    same_fit(VC_FIT_KF, "data/bench/kf.csv", "data/bench/layouts/kf_excel.csv",
             "i_A=\"Current (mA)\",F_N=\"Force (N)\"");
    /* the same with the unit in the key, and the name case-insensitively */
    same_fit(VC_FIT_KF, "data/bench/kf.csv", "data/bench/layouts/kf_excel.csv",
             "i_mA=current (mA), F_N=Force (N)");
    /* and without a map: "Current" and "Force" are words for i and F */
    same_fit(VC_FIT_KF, "data/bench/kf.csv", "data/bench/layouts/kf_excel.csv", NULL);
}

static void test_unit_suffix(void **state)
{
    (void)state;
    same_fit(VC_FIT_KF, "data/bench/kf.csv", "data/bench/layouts/kf_mA.csv", NULL);
}

static void test_rigol_trailing_commas(void **state)
{
    (void)state;
    /* with T_degC found, so R_20degC as well */
    same_fit(VC_FIT_R, "data/bench/r.csv", "data/bench/layouts/r_rigol.csv", NULL);
}

static void test_tab_units_row(void **state)
{
    (void)state;
    same_fit(VC_FIT_KFX, "data/bench/kfx.csv", "data/bench/layouts/kfx_tab.csv", NULL);
}

static void test_semicolon_units_row_brackets(void **state)
{
    (void)state;
    same_fit(VC_FIT_HALL, "data/bench/hall_slow.csv", "data/bench/layouts/hall_semicolon.csv",
             NULL);
}

/* Scaling by the unit: a record in mA and ms gives the same fit as in A and s, and
 * degC against K shifts by 273.15. */
static void test_scaling_by_unit(void **state)
{
    (void)state;
    char *a = vc_test_tmpfile("i_A,V_V,T_K\n0.1,1.3,300\n0.2,2.6,301\n0.3,3.91,302\n"
                              "0.4,5.2,303\n0.5,6.52,304\n0.6,7.8,305\n",
                              ".csv");
    char *b = vc_test_tmpfile("i_A,V_V,T_degC\n0.1,1.3,26.85\n0.2,2.6,27.85\n0.3,3.91,28.85\n"
                              "0.4,5.2,29.85\n0.5,6.52,30.85\n0.6,7.8,31.85\n",
                              ".csv");
    vc_fit_result *ra = fit_file(VC_FIT_R, a, NULL, 0);
    vc_fit_result *rb = fit_file(VC_FIT_R, b, NULL, 0);
    assert_true(ra->r.have_temp && rb->r.have_temp);
    assert_true(fabs(ra->r.t_mean_K - (302.5)) < 1e-9);
    assert_true(fabs(ra->r.t_mean_K - rb->r.t_mean_K) < 1e-9);
    assert_true(vc_test_reldiff(vc_fit_param_get(ra, "R_20degC")->value,
                                vc_fit_param_get(rb, "R_20degC")->value) < 1e-12);
    vc_fit_result_free(&ra);
    vc_fit_result_free(&rb);
    unlink(a);
    unlink(b);
    free(a);
    free(b);
}

static void refused(const char *kind, const char *file, const char *extra, const char *const *want)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "fit %s %s %s", kind, file, extra ? extra : "");
    char *out = NULL, *errs = NULL;
    int rc = vc_test_vcoil_run(cmd, &out, &errs);
    if (rc != 2)
        fail_msg("%s: exit %d (2 expected): %s", cmd, rc, errs);
    for (int i = 0; want[i]; i++)
        if (!strstr(errs, want[i]))
            fail_msg("%s: '%s' not in: %s", cmd, want[i], errs);
    free(out);
    free(errs);
}

/* A refused record names what the kind needs and what the header has. */
static void test_refused_messages(void **state)
{
    (void)state;
    char *de = vc_test_tmpfile("Strom (mA);Kraft (N)\n100;3,5\n200;7,1\n300;10,7\n", ".csv");
    char base[300];
    snprintf(base, sizeof base, "%s:1", de);
    const char *const need_kf[] = {base, "needs the columns i_A, F_N",
                                   "the header has: Strom (mA), Kraft (N)", NULL};
    refused("kf", de, NULL, need_kf);
    unlink(de);
    free(de);
    /* a word for the quantity without any unit is not given a default unit */
    char *nu = vc_test_tmpfile("Current,Force (N)\n0.1,3.5\n0.2,7.1\n0.3,10.7\n", ".csv");
    const char *const nounit[] = {"column 'Current' for i_A has no unit", NULL};
    refused("kf", nu, NULL, nounit);
    unlink(nu);
    free(nu);
    const char *const need_dyn[] = {"needs the columns t_s, V_V, i_A, x_m",
                                    "the header has: i_A, F_N", NULL};
    refused("dynamic", "data/bench/kf.csv", NULL, need_dyn);
    /* a unit of another quantity, a mapping to no column, a key of another fit */
    const char *const unit[] = {"unit 'N' is not a current unit", NULL};
    refused("kf", "data/bench/layouts/kf_excel.csv",
            "--columns 'i_A=Force (N),F_N=Force (N)'", unit);
    const char *const nocol[] = {"no column 'Strom'", "the header has: Current (mA)", NULL};
    refused("kf", "data/bench/layouts/kf_excel.csv", "--columns i_A=Strom", nocol);
    const char *const other[] = {"--columns x_m: not a column of this fit", NULL};
    refused("kf", "data/bench/kf.csv", "--columns x_m=i_A", other);
    /* --sep forced wrong: the whole line is one column, its commas decimal commas */
    const char *const sep[] = {"kf.csv:4: column 'i_A,F_N'", "is not a number", NULL};
    refused("kf", "data/bench/kf.csv", "--sep ';'", sep);
}

/* --sep: a tab file read with the tab given, and a bad --sep is a usage error. */
static void test_sep_option(void **state)
{
    (void)state;
    vc_fit_result *a = fit_file(VC_FIT_KFX, "data/bench/layouts/kfx_tab.csv", NULL, '\t');
    vc_fit_result *b = fit_file(VC_FIT_KFX, "data/bench/kfx.csv", NULL, 0);
    assert_true(vc_test_reldiff(vc_fit_param_get(a, "Kf_center")->value,
                                vc_fit_param_get(b, "Kf_center")->value) < 1e-9);
    vc_fit_result_free(&a);
    vc_fit_result_free(&b);
    char *out = NULL, *errs = NULL;
    assert_int_equal(vc_test_vcoil_run("fit kf data/bench/kf.csv --sep x", &out, &errs), 1);
    assert_non_null(strstr(errs, "--sep"));
    free(out);
    free(errs);
    assert_int_equal(
        vc_test_vcoil_run("fit kfx data/bench/layouts/kfx_tab.csv --sep tab --json", &out, &errs),
        0);
    assert_non_null(strstr(out, "\"Kf_center_N_per_A\""));
    free(out);
    free(errs);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_excel_semicolon_decimal_comma),
        cmocka_unit_test(test_unit_suffix),
        cmocka_unit_test(test_rigol_trailing_commas),
        cmocka_unit_test(test_tab_units_row),
        cmocka_unit_test(test_semicolon_units_row_brackets),
        cmocka_unit_test(test_scaling_by_unit),
        cmocka_unit_test(test_refused_messages),
        cmocka_unit_test(test_sep_option),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
