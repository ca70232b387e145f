/* test_cli.c - end-to-end: run the vcoil binary, check exit codes, stdout JSON
 * and stderr messages for good and bad inputs. */
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "actuator/actuator.h"
#include "core/design.h"
#include "core/fileio.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

static void test_help_and_usage(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(vc_test_vcoil_run("--help", &out, &err), 0);
    assert_non_null(strstr(out, "model"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("frobnicate", &out, &err), 1);
    assert_non_null(strstr(err, "unknown command"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --bogus", &out, &err), 1);
    assert_non_null(strstr(err, "unknown option '--bogus'"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("model", &out, &err), 1);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("model --help", &out, &err), 0);
    assert_non_null(strstr(out, "usage: vcoil model"));
    free(out);
    free(err);
}

/* The JSON on stdout equals the library's own evaluation of the same design. */
static void test_model_json(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_non_null(strstr(err, "force constant")); /* human summary went to stderr */

    vc_design_file *df = NULL;
    vc_error e;
    assert_int_equal(vc_design_load(DESIGN, NULL, 0, &df, &e), VC_OK);
    vc_actuator_params p;
    double hb, lb;
    vc_actuator_params_from_design(&df->d, &p, &hb, &lb);
    vc_actuator a;
    assert_int_equal(vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, &e), VC_OK);
    assert_true(vc_test_reldiff(vc_test_json_num(j, "R_ohm"), a.R_ohm) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    assert_true(vc_test_reldiff(vc_test_json_num(j, "Kf_N_per_A"), a.Kf_N_per_A) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    assert_true(vc_test_reldiff(vc_test_json_num(j, "mass_kg"), a.mass_kg) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    assert_true(vc_test_json_num(j, "N_turns") == 218);
    assert_true(vc_test_reldiff(vc_test_json_num(j, "B_gap_T"), a.B_T) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    assert_true(vc_test_reldiff(vc_test_json_num(j, "D_m"), a.D_m) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    assert_true(vc_test_reldiff(vc_test_json_num(j, "e_m"), a.e_m) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    assert_true(vc_test_reldiff(vc_test_json_num(j, "L_H"), a.L_H) < 4e-16); /* cJSON: %.15g unless that fails to round-trip within 1 ulp */
    /* near Table 2 */
    assert_true(fabs(vc_test_json_num(j, "R_ohm") - 10.78) < 0.1);
    cJSON_Delete(j);
    vc_design_free(&df);
    free(out);
    free(err);

    /* --set reaches the model: D = (12 - 4.1) / 2 = 3.95 mm */
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --json --set key.width=\"12 mm\"", &out, &err), 0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(vc_test_reldiff(vc_test_json_num(j, "D_m"), 3.95e-3) < 1e-12);
    cJSON_Delete(j);
    free(out);
    free(err);

    /* --current: bundle density N i / (h_b l_b) = 218 * 1 / 41.58 = 5.242905 A/mm2 */
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --json --current 1A", &out, &err), 0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(vc_test_reldiff(vc_test_json_num(j, "j_bundle_A_per_mm2"), 5.242905) < 1e-6);
    cJSON_Delete(j);
    free(out);
    free(err);
}

/* Every bad design in the corpus: exit 2 and `vcoil: error: FILE:LINE:`. */
static void test_bad_designs(void **state)
{
    (void)state;
    DIR *d = opendir("tests/data/bad");
    assert_non_null(d);
    struct dirent *ent;
    int n = 0;
    while ((ent = readdir(d))) {
        if (strncmp(ent->d_name, "design_", 7) != 0)
            continue;
        int line = atoi(strstr(ent->d_name, ".L") + 2);
        char args[600], want[600], *out, *err;
        snprintf(args, sizeof args, "model tests/data/bad/%s --json", ent->d_name);
        int rc = vc_test_vcoil_run(args, &out, &err);
        if (line > 0)
            snprintf(want, sizeof want, "vcoil: error: tests/data/bad/%s:%d: ", ent->d_name, line);
        else
            snprintf(want, sizeof want, "vcoil: error: tests/data/bad/%s: ", ent->d_name);
        if (rc != 2 || !strstr(err, want))
            fail_msg("%s: exit %d, stderr '%s', expected '%s'", ent->d_name, rc, err, want);
        assert_string_equal(out, ""); /* no partial output */
        free(out);
        free(err);
        n++;
    }
    closedir(d);
    assert_true(n >= 10);

    char *out, *err;
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --set coil.fill_factor=7", &out, &err), 2);
    assert_non_null(strstr(err, "vcoil: error: --set:1: coil.fill_factor = 7 is out of range"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("model /nonexistent/x.ini", &out, &err), 2);
    assert_non_null(strstr(err, "/nonexistent/x.ini: cannot open"));
    free(out);
    free(err);
}

static void test_design_show_and_schema(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(vc_test_vcoil_run("design show " DESIGN " --set coil.turns=150", &out, &err), 0);
    assert_non_null(strstr(out, "width = 14 mm"));
    assert_non_null(strstr(out, DESIGN ":7"));
    assert_non_null(strstr(out, "turns = 150"));
    assert_non_null(strstr(out, "--set #1"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("design schema --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_true(cJSON_IsArray(j));
    assert_int_equal(cJSON_GetArraySize(j), vc_design_n_keys());
    cJSON_Delete(j);
    free(out);
    free(err);
}

/* The README's design reference is the schema's own output, verbatim. */
static void test_readme_schema_current(void **state)
{
    (void)state;
    char *out, *err, *readme = NULL;
    vc_error e;
    assert_int_equal(vc_test_vcoil_run("design schema --markdown", &out, &err), 0);
    assert_int_equal(vc_file_read_all("README.md", &readme, NULL, &e), VC_OK);
    if (!strstr(readme, out))
        fail_msg("README.md design reference is stale: run `make readme`");
    free(readme);
    free(out);
    free(err);
}

static void test_run_writes_outputs(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_runXXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[600], path[700], *out, *err;
    snprintf(args, sizeof args, "run " DESIGN " -o %s/out", dir);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    free(out);
    free(err);
    char *text = NULL;
    vc_error e;
    snprintf(path, sizeof path, "%s/out/results.json", dir);
    assert_int_equal(vc_file_read_all(path, &text, NULL, &e), VC_OK);
    cJSON *j = cJSON_Parse(text);
    assert_non_null(cJSON_GetObjectItem(j, "model"));
    assert_true(fabs(vc_test_json_num(cJSON_GetObjectItem(j, "model"), "R_ohm") - 10.79) < 0.01);
    /* the firmware header carries the FEM's Kf (the design leaves control.kf at auto),
     * which differs from the analytic one by the saturation and fringing */
    double kf_fem = vc_test_json_num(cJSON_GetObjectItem(j, "fem"), "Kf_N_per_A");
    double kf_model = vc_test_json_num(cJSON_GetObjectItem(j, "model"), "Kf_N_per_A");
    double kf_fw = vc_test_json_num(cJSON_GetObjectItem(j, "firmware"), "Kf_N_per_A");
    assert_true(fabs(kf_fw - kf_fem) < 1e-9 * kf_fem);
    assert_true(fabs(kf_model - kf_fem) > 0.02 * kf_model);
    assert_true(cJSON_GetArraySize(cJSON_GetObjectItem(j, "transient")) >= 1);
    /* Kf over the stroke (x from rest, -8..8 mm) has at rest the value of the separate
     * FEM solve and peaks at the field's centre, coil.rest_offset away; the header
     * carries its table for the compensation */
    const cJSON *fs = cJSON_GetObjectItem(j, "fem_stroke");
    double kf_planar = vc_test_json_num(cJSON_GetObjectItem(j, "fem"), "Kf_planar_N_per_A");
    const cJSON *p0 = cJSON_GetArrayItem(cJSON_GetObjectItem(fs, "points"), 8);
    assert_true(fabs(vc_test_json_num(p0, "x_m")) < 1e-12);
    assert_true(vc_test_reldiff(vc_test_json_num(p0, "Kf_N_per_A"), kf_planar) < 1e-3);
    assert_true(vc_test_json_num(fs, "Kf_max_N_per_A") >= vc_test_json_num(p0, "Kf_N_per_A"));
    /* the plant's table is the stroke's Kf with the end effect along the key */
    assert_true(vc_test_reldiff(vc_test_json_num(p0, "Kf_end_N_per_A"), kf_fem) < 1e-3);
    double off = vc_test_json_num(fs, "rest_offset_m");
    assert_true(fabs(vc_test_json_num(fs, "x_max_m") + off) <= 0.5e-3 + 1e-9); /* 1 mm steps */
    char *hdr = NULL;
    snprintf(path, sizeof path, "%s/out/actuator_params.h", dir);
    assert_int_equal(vc_file_read_all(path, &hdr, NULL, &e), VC_OK);
    assert_non_null(strstr(hdr, "#define VC_FW_KFX_N                  17 "));
    free(hdr);
    cJSON_Delete(j);
    free(text);
    /* the effective design it wrote loads back */
    snprintf(path, sizeof path, "%s/out/design.ini", dir);
    vc_design_file *df = NULL;
    assert_int_equal(vc_design_load(path, NULL, 0, &df, &e), VC_OK);
    assert_int_equal(df->d.coil.turns, 218);
    vc_design_free(&df);
    /* and a run fed that file may not overwrite it */
    snprintf(args, sizeof args, "run %s/out/design.ini -o %s/out", dir, dir);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 2);
    assert_non_null(strstr(err, "refusing to overwrite"));
    free(out);
    free(err);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_and_usage),
        cmocka_unit_test(test_model_json),
        cmocka_unit_test(test_bad_designs),
        cmocka_unit_test(test_design_show_and_schema),
        cmocka_unit_test(test_readme_schema_current),
        cmocka_unit_test(test_run_writes_outputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
