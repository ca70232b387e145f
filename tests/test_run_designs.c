/* test_run_designs.c - `vcoil run` on every shipped design (reduced mesh,
 * fem.size_scale = 2): each sizes with the FEM in the loop, writes
 * design.sized.ini with every sized value explicit, and verifies that file; each
 * passes its checks or fails naming the limit, its value and what to change (issue
 * 11). --as-is verifies the input as it is and writes no sized design. */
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

#include "core/design.h"
#include "core/fileio.h"
#include "testutil.h"

static const char *const LIMITS[] = {"voltage_peak", "current_peak", "j_peak", "j_rms",
                                     "temperature_rise", "force_rms_error", "force_peak_error",
                                     "latency"};

static cJSON *read_json(const char *path)
{
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all(path, &text, NULL, &err), VC_OK);
    cJSON *j = cJSON_Parse(text);
    free(text);
    assert_non_null(j);
    return j;
}

static void run_design(const char *design)
{
    char dir[] = "/tmp/vctest_rund_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const char *argv[] = {"run", design, "-o", dir, "--set", "fem.size_scale=2"};
    char *out = NULL, *err = NULL;
    int rc = vc_test_vcoil_argv(6, argv, &out, &err);
    printf("# %s: exit %d\n", design, rc);
    if (rc == 4) { /* a failed check names its limit, value and remedy */
        const char *m = strstr(err, "a transient check failed: ");
        assert_non_null(m);
        int named = 0;
        for (size_t k = 0; k < sizeof LIMITS / sizeof LIMITS[0]; k++)
            named |= strstr(m, LIMITS[k]) != NULL;
        assert_true(named);
        printf("#   %s", m);
    } else if (rc != 0) {
        fail_msg("%s: exit %d: %s", design, rc, err);
    }
    /* the sized design: every sized value explicit, and loadable as it is */
    char path[300];
    snprintf(path, sizeof path, "%s/design.sized.ini", dir);
    vc_design_file *df = NULL;
    vc_error e;
    assert_int_equal(vc_design_load(path, NULL, 0, &df, &e), VC_OK);
    assert_true(df->d.magnet.thickness_m > 0 && df->d.magnet.height_m > 0 && df->d.coil.turns > 0);
    snprintf(path, sizeof path, "%s/results.json", dir);
    cJSON *j = read_json(path);
    assert_string_equal(cJSON_GetObjectItem(j, "sized_design")->valuestring, "design.sized.ini");
    cJSON *fs = cJSON_GetObjectItem(cJSON_GetObjectItem(j, "size"), "fem_sizing");
    /* converged, or (the reduced mesh's coarser noise: viennese_key, KKT 9.8e-3 here,
     * 1.1e-3 converged on the default mesh) stopped where the FEM cannot resolve a
     * further decrease */
    const char *status = cJSON_GetObjectItem(fs, "status")->valuestring;
    printf("#   FEM sizing: %s\n", status);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(fs, "converged")) ||
                (strstr(status, "resolution") && vc_test_json_num(fs, "kkt_residual") < 2e-2));
    /* the later stages ran on the written file: its coil is the written design's (the
     * FEM optimum's wire with whole turns) */
    cJSON *wr = cJSON_GetObjectItem(fs, "written");
    assert_true(fabs(df->d.coil.height_m - vc_test_json_num(wr, "h_b_m")) < 1e-8);
    assert_true(fabs(df->d.coil.thickness_m - vc_test_json_num(wr, "l_b_m")) < 1e-8);
    cJSON *wire = cJSON_GetObjectItem(fs, "wire");
    assert_true(vc_test_json_num(wire, "N_turns") == df->d.coil.turns);
    cJSON *fem = cJSON_GetObjectItem(j, "fem");
    assert_true(vc_test_json_num(fem, "N_turns") == df->d.coil.turns);
    /* the FEM of the written design at its design current, with the coil at the field's
     * centre (the run's FEM stage solves at rest, coil.rest_offset from it; the half
     * model as there), against the
     * sizing's magnets-only Kf there, both along the key (the end effect): the coil's own field shifts it by under 0.2 %
     * (measured 1e-4) */
    char cmd[600];
    snprintf(cmd, sizeof cmd, "fem %s/design.sized.ini --set fem.size_scale=2 --current design "
             "--symmetry half --set coil.rest_offset=0 --json", dir);
    char *fout = NULL, *ferr = NULL;
    assert_int_equal(vc_test_vcoil_run(cmd, &fout, &ferr), 0);
    cJSON *fc = cJSON_Parse(fout);
    assert_non_null(fc);
    assert_true(vc_test_json_num(fc, "position_centre_m") == 0.0);
    double kf_w = vc_test_json_num(fc, "Kf_N_per_A"), kf_s = vc_test_json_num(fs, "Kf_N_per_A");
    printf("#   Kf: sizing %.5g N/A, the written design's FEM at the centre %.5g N/A (at rest %.5g)\n",
           kf_s, kf_w, vc_test_json_num(fem, "Kf_N_per_A"));
    assert_true(vc_test_reldiff(kf_w, kf_s) < 2e-3);
    cJSON_Delete(fc);
    free(fout);
    free(ferr);
    /* the transient's plant L is the FEM's incremental L with the end turns */
    assert_true(vc_test_json_num(fem, "L_incremental_total_H") > vc_test_json_num(fem, "L_incremental_H"));
    cJSON_Delete(j);
    vc_design_free(&df);
    free(out);
    free(err);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static void test_grand_key(void **state)
{
    (void)state;
    run_design("data/designs/grand_key.ini");
}

static void test_narrow_key(void **state)
{
    (void)state;
    run_design("data/designs/narrow_key.ini");
}

static void test_n48_key(void **state)
{
    (void)state;
    run_design("data/designs/n48_key.ini");
}

static void test_viennese_key(void **state)
{
    (void)state;
    run_design("data/designs/viennese_key.ini");
}

/* --as-is: the input verified as it is; no sized design written. A force-error limit
 * below what the loop achieves (19 N peak on soft) fails the check, named with its
 * value, its limit key and a remedy. */
static void test_as_is(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_runa_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const char *argv[] = {"run", "data/designs/narrow_key.ini", "-o", dir, "--as-is", "--set",
                          "fem.size_scale=2", "--set", "limits.force_peak_error_max=10N", "--json"};
    char *out = NULL, *err = NULL;
    int rc = vc_test_vcoil_argv(10, argv, &out, &err);
    assert_int_equal(rc, 4);
    assert_non_null(strstr(err, "soft: force_peak_error "));
    assert_non_null(strstr(err, "> limits.force_peak_error_max 10 N: "));
    char path[300];
    snprintf(path, sizeof path, "%s/design.sized.ini", dir);
    assert_int_equal(access(path, F_OK), -1);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_null(cJSON_GetObjectItem(j, "sized_design"));
    assert_null(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "size"), "fem_sizing"));
    /* the FEM saw the input's own coil */
    assert_true(vc_test_json_num(cJSON_GetObjectItem(j, "fem"), "N_turns") == 154);
    cJSON_Delete(j);
    free(out);
    free(err);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grand_key),
        cmocka_unit_test(test_narrow_key),
        cmocka_unit_test(test_n48_key),
        cmocka_unit_test(test_viennese_key),
        cmocka_unit_test(test_as_is),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
