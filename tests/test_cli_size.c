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
    snprintf(profile_path, sizeof profile_path, "/tmp/vctest_prof_%ld.csv", (long)getpid());
    return vc_test_write_strike(profile_path);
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


/* The h_b and l_b Ipopt found for the first problem of a size --json document. */
static void first_optimum(const char *json, double *h, double *l)
{
    cJSON *j = cJSON_Parse(json);
    assert_non_null(j);
    cJSON *ip = cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(j, "profiles"), 0), "ipopt");
    *h = vc_test_json_num(ip, "h_b_m");
    *l = vc_test_json_num(ip, "l_b_m");
    cJSON_Delete(j);
}

static char *read_text(const char *path)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    static char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    fclose(fp);
    buf[n] = '\0';
    return buf;
}

/* size --write: the input with the sized values, each changed line commented with
 * its origin and old value, --set overrides carried into the file, magnet
 * thickness explicit; read back and sized again it lands on the same optimum (the
 * fixed D makes the width budget an active limit at that very point); it never
 * overwrites its input. */
static void test_size_write(void **state)
{
    (void)state;
    char args[900], sized[256], *out, *err;
    snprintf(sized, sizeof sized, "/tmp/vctest_sized_%ld.ini", (long)getpid());
    snprintf(args, sizeof args,
             "size " DESIGN " --profile %s --field analytic --set key.width=12mm --write %s --json",
             profile_path, sized);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    double h0, l0;
    first_optimum(out, &h0, &l0);
    cJSON *j = cJSON_Parse(out);
    assert_string_equal(cJSON_GetObjectItem(j, "written")->valuestring, sized);
    cJSON_Delete(j);
    free(out);
    free(err);
    const char *t = read_text(sized);
    assert_non_null(strstr(t, "; vcoil size: h_b, analytic optimum (was 19.8 mm)"));
    assert_non_null(strstr(t, "; vcoil size: l_b, analytic optimum (was 2.1 mm)"));
    assert_non_null(strstr(t, "width = 12mm ; vcoil size: --set #1 (was 14 mm)"));
    assert_non_null(strstr(t, "(was auto)"));      /* magnet.thickness made explicit */
    assert_null(strstr(t, "thickness = auto"));
    /* comments of untouched lines survive */
    assert_non_null(strstr(t, "paper 2.5.1: m < 0.075 kg"));
    snprintf(args, sizeof args, "size %s --profile %s --field analytic --json", sized, profile_path);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    double h1, l1;
    first_optimum(out, &h1, &l1);
    printf("# written %.6f x %.6f mm, sized again %.6f x %.6f mm\n", h0 * 1e3, l0 * 1e3, h1 * 1e3, l1 * 1e3);
    /* the file holds 1 nm, rounded inward; Ipopt stops at xtol 1e-10 relative (3 nm) */
    assert_true(fabs(h1 - h0) < 1e-8 && fabs(l1 - l0) < 1e-8);
    free(out);
    free(err);
    /* never the input, nothing written */
    snprintf(args, sizeof args, "size %s --profile %s --write %s", sized, profile_path, sized);
    const char *before = strdup(read_text(sized));
    assert_int_not_equal(vc_test_vcoil_run(args, &out, &err), 0);
    assert_non_null(strstr(err, "refusing to overwrite"));
    assert_string_equal(read_text(sized), before);
    free((void *)before);
    free(out);
    free(err);
    unlink(sized);
}

/* size --field fem (reduced mesh): the FEM optimum with its KKT residual and solves,
 * written (whole turns of the chosen wire next to it) and sized again by the FEM writes
 * the same bundle, wire and turns: the written design is a fixed point (along the mass
 * limit E_j is flat, 0.07 % between the continuous optimum and the written bundle, within
 * the loop's KKT tolerance, so the loop started from the file stops there). */
static void test_size_field_fem(void **state)
{
    (void)state;
    char args[900], sized[256], *out, *err;
    snprintf(sized, sizeof sized, "/tmp/vctest_fsized_%ld.ini", (long)getpid());
    snprintf(args, sizeof args, "size " DESIGN " --field fem --set fem.size_scale=2 --write %s --json", sized);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_string_equal(cJSON_GetObjectItem(j, "field")->valuestring, "fem");
    cJSON *f = cJSON_GetObjectItem(j, "fem_sizing");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(f, "converged")));
    /* below 5e-3: the loop may end at the FEM's resolution (test_cli_fem_sizing.c) */
    assert_true(vc_test_json_num(f, "kkt_residual") < 5e-3);
    assert_true(vc_test_json_num(f, "fem_solves") > 4);
    cJSON *w0 = cJSON_GetObjectItem(f, "written");
    double h0 = vc_test_json_num(w0, "h_b_m"), l0 = vc_test_json_num(w0, "l_b_m");
    double n0 = vc_test_json_num(cJSON_GetObjectItem(f, "wire"), "N_turns");
    /* the FEM's Kf is below eq. 7's (saturation, fringing): so is E_j's optimum worse */
    assert_true(vc_test_json_num(f, "kf_ratio") < 1);
    cJSON *comb = cJSON_GetObjectItem(cJSON_GetObjectItem(j, "combined"), "ipopt");
    assert_true(vc_test_json_num(f, "E_j_J") > vc_test_json_num(comb, "E_j_J"));
    cJSON_Delete(j);
    free(out);
    free(err);
    const char *t = read_text(sized);
    assert_non_null(strstr(t, "h_b, FEM optimum (was 19.8 mm)"));
    snprintf(args, sizeof args, "size %s --field fem --json", sized);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    j = cJSON_Parse(out);
    f = cJSON_GetObjectItem(j, "fem_sizing");
    cJSON *w1 = cJSON_GetObjectItem(f, "written");
    double h1 = vc_test_json_num(w1, "h_b_m"), l1 = vc_test_json_num(w1, "l_b_m");
    double n1 = vc_test_json_num(cJSON_GetObjectItem(f, "wire"), "N_turns");
    printf("# written %.5f x %.5f mm, %g turns; sized again from the file %.5f x %.5f mm, %g turns "
           "(%g solves)\n",
           h0 * 1e3, l0 * 1e3, n0, h1 * 1e3, l1 * 1e3, n1, vc_test_json_num(f, "fem_solves"));
    assert_true(vc_test_reldiff(h0, h1) < 1e-3 && vc_test_reldiff(l0, l1) < 1e-3 && n0 == n1);
    cJSON_Delete(j);
    free(out);
    free(err);
    /* a word that is not a field */
    assert_int_equal(vc_test_vcoil_run("size " DESIGN " --field magic", &out, &err), 1);
    assert_non_null(strstr(err, "analytic or fem"));
    free(out);
    free(err);
    unlink(sized);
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
        cmocka_unit_test(test_size_write),
        cmocka_unit_test(test_size_field_fem),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
