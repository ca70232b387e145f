/* test_cli_size.c - `vcoil size` end to end on a synthetic profile: both solvers
 * agree, infeasible limits exit 4 naming the limit, sweeps and the Pareto front
 * have the monotonic trends physics demands. */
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

#include <cjson/cJSON.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "core/consts.h"
#include "core/csv.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"
static char profile_path[256];

static int setup(void **state)
{
    (void)state;
    enum { N = 2001 };
    static double rows[N * 5];
    const double T = 0.4;
    for (int i = 0; i < N; i++) {
        double t = T * i / (N - 1), w = 2 * VC_PI / T, u = (t - 0.12) / 0.01;
        rows[5 * i + 0] = t;
        rows[5 * i + 1] = 3e-3 * (1 - cos(w * t));
        rows[5 * i + 2] = 3e-3 * w * sin(w * t);
        rows[5 * i + 3] = 3e-3 * w * w * cos(w * t);
        rows[5 * i + 4] = 3 + 40 * exp(-u * u);
    }
    snprintf(profile_path, sizeof profile_path, "/tmp/vctest_prof_%ld.csv", (long)getpid());
    const char *names[5] = {"t_s", "x_m", "v_m_per_s", "a_m_per_s2", "F_N"};
    vc_error err;
    return vc_csv_write(profile_path, "synthetic strike", names, 5, rows, N, &err) == VC_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    unlink(profile_path);
    return 0;
}

static void test_size_both(void **state)
{
    (void)state;
    char args[600], *out, *err;
    snprintf(args, sizeof args, "size " DESIGN " --profile %s --optimizer both --json", profile_path);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    cJSON *p0 = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "profiles"), 0);
    cJSON *ip = cJSON_GetObjectItem(p0, "ipopt"), *nl = cJSON_GetObjectItem(p0, "nlopt");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(ip, "converged")));
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(nl, "converged")));
    assert_true(vc_test_json_num(p0, "E_j_relative_difference") < 1e-4);
    assert_true(vc_test_reldiff(vc_test_json_num(ip, "h_b_m"), vc_test_json_num(nl, "h_b_m")) < 1e-3);
    /* the mass limit binds (75 g) with a positive multiplier */
    assert_true(fabs(vc_test_json_num(ip, "mass_kg") - 0.075) < 1e-6);
    cJSON *act = cJSON_GetArrayItem(cJSON_GetObjectItem(ip, "active_constraints"), 0);
    assert_string_equal(cJSON_GetObjectItem(act, "name")->valuestring, "mass");
    assert_true(vc_test_json_num(act, "multiplier") > 0);
    /* D from the width budget: (w - l_b - 2 g) / 2 */
    assert_true(fabs(vc_test_json_num(ip, "D_m") - (0.014 - vc_test_json_num(ip, "l_b_m") - 0.002) / 2) < 1e-12);
    assert_true(vc_test_json_num(ip, "evaluations") >= 1);
    cJSON *w = cJSON_GetObjectItem(j, "wire");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(w, "feasible")));
    assert_true(vc_test_json_num(w, "V_peak_V") <= 15 && vc_test_json_num(w, "i_peak_A") <= 2);
    cJSON *dc = cJSON_GetObjectItem(j, "design_coil");
    assert_true(vc_test_json_num(dc, "N_turns") == 218);
    cJSON_Delete(j);
    free(out);
    free(err);
}

static void test_size_infeasible(void **state)
{
    (void)state;
    char args[600], *out, *err;
    snprintf(args, sizeof args, "size " DESIGN " --profile %s --set limits.j_peak_max=\"0.05 A/mm2\"",
             profile_path);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 4);
    assert_non_null(strstr(err, "cannot all be met"));
    assert_non_null(strstr(err, "j_peak"));
    free(out);
    free(err);
    /* a key too narrow for any coil within the bounds */
    snprintf(args, sizeof args, "size " DESIGN " --profile %s --set key.width=\"3.5 mm\" --set coil.thickness=\"0.5 mm\" --set coil.turns=auto", profile_path);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 4);
    free(out);
    free(err);
    snprintf(args, sizeof args, "size " DESIGN " --profile /nonexistent.csv");
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 2);
    free(out);
    free(err);
}

/* A wider key leaves room for thicker magnets: the optimum E_j must fall. */
static void test_size_sweep(void **state)
{
    (void)state;
    char csv[256], args[800], *out, *err;
    snprintf(csv, sizeof csv, "/tmp/vctest_sweep_%ld.csv", (long)getpid());
    snprintf(args, sizeof args,
             "size " DESIGN " --profile %s --sweep key.width=10mm:18mm:5 --csv %s --optimizer ipopt",
             profile_path, csv);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    vc_csv *c = NULL;
    vc_error e;
    assert_int_equal(vc_csv_read(csv, &c, &e), VC_OK);
    assert_int_equal(c->n_rows, 5);
    int iw = vc_csv_col(c, "key_width_m"), ie = vc_csv_col(c, "E_j_J");
    assert_true(iw >= 0 && ie >= 0);
    assert_true(fabs(vc_csv_at(c, 0, iw) - 0.010) < 1e-12 && fabs(vc_csv_at(c, 4, iw) - 0.018) < 1e-12);
    for (int r = 1; r < 5; r++)
        assert_true(vc_csv_at(c, r, ie) < vc_csv_at(c, r - 1, ie));
    vc_csv_free(&c);
    unlink(csv);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("size " DESIGN " --sweep key.width=10mm:18mm", &out, &err), 1);
    free(out);
    free(err);
}

/* Along the epsilon-constraint front, a heavier allowed coil never costs more energy. */
static void test_size_pareto(void **state)
{
    (void)state;
    char args[600], *out, *err;
    snprintf(args, sizeof args, "size " DESIGN " --profile %s --pareto 5 --json", profile_path);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    cJSON *arr = cJSON_GetObjectItem(j, "pareto");
    int n = cJSON_GetArraySize(arr);
    assert_true(n >= 4);
    for (int i = 1; i < n; i++) {
        cJSON *a = cJSON_GetArrayItem(arr, i - 1), *b = cJSON_GetArrayItem(arr, i);
        assert_true(vc_test_json_num(b, "mass_kg") > vc_test_json_num(a, "mass_kg"));
        assert_true(vc_test_json_num(b, "E_j_J") < vc_test_json_num(a, "E_j_J"));
    }
    cJSON_Delete(j);
    free(out);
    free(err);
}

/* The paper's case (2.6): its built-in profiles, 0.33 mm wire and N = 218 keep
 * within 2 A and 15 V; and both solvers agree on the default design. */
static void test_size_paper_case(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(vc_test_vcoil_run("size " DESIGN " --optimizer both --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    cJSON *dc = cJSON_GetObjectItem(j, "design_coil");
    assert_true(vc_test_json_num(dc, "N_turns") == 218 && vc_test_reldiff(vc_test_json_num(dc, "wire_d_m"), 0.33e-3) < 1e-12);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(dc, "feasible")));
    assert_true(vc_test_json_num(dc, "V_peak_V") <= 15 && vc_test_json_num(dc, "i_peak_A") <= 2);
    cJSON *pr;
    int n = 0;
    cJSON_ArrayForEach(pr, cJSON_GetObjectItem(j, "profiles"))
    {
        assert_true(vc_test_json_num(pr, "E_j_relative_difference") < 1e-4);
        n++;
    }
    assert_int_equal(n, 2);
    assert_true(vc_test_json_num(cJSON_GetObjectItem(j, "combined"), "E_j_relative_difference") < 1e-4);
    cJSON_Delete(j);
    free(out);
    free(err);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_size_both),
        cmocka_unit_test(test_size_infeasible),
        cmocka_unit_test(test_size_sweep),
        cmocka_unit_test(test_size_pareto),
        cmocka_unit_test(test_size_paper_case),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
