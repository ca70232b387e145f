/* test_cli_fem.c - `vcoil mesh` and `vcoil fem` end to end: files that read back,
 * SPEC keys, and physics the numbers must obey. */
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

#include "mesh/mesh.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

static int vcoil(const char *args, char **out, char **err)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "%s %s", vc_test_vcoil(), args);
    return vc_test_run(cmd, out, err);
}

static double num(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!cJSON_IsNumber(v))
        fail_msg("JSON key %s missing", key);
    return v->valuedouble;
}

static void test_mesh_command(void **state)
{
    (void)state;
    char msh[128], vtu[128], args[512], *out, *err;
    snprintf(msh, sizeof msh, "/tmp/vctest_%ld.msh", (long)getpid());
    snprintf(vtu, sizeof vtu, "/tmp/vctest_%ld.vtu", (long)getpid());
    snprintf(args, sizeof args, "mesh " DESIGN " -o %s --vtk %s --json", msh, vtu);
    assert_int_equal(vcoil(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    vc_mesh *m = NULL;
    vc_error e;
    assert_int_equal(vc_mesh_read_msh(msh, &m, &e), VC_OK);
    assert_int_equal(m->n_nodes, (int)num(j, "nodes"));
    assert_int_equal(m->n_tri, (int)num(j, "triangles"));
    assert_true(num(j, "min_angle_deg") > 20.0);
    assert_int_equal(access(vtu, R_OK), 0);
    vc_mesh_free(&m);
    cJSON_Delete(j);
    unlink(msh);
    unlink(vtu);
    free(out);
    free(err);
    /* a finer mesh on request: size_scale 0.5 gives about 4x the triangles */
    snprintf(args, sizeof args, "mesh " DESIGN " -o %s --json --set fem.size_scale=0.5", msh);
    assert_int_equal(vcoil(args, &out, &err), 0);
    cJSON *j2 = cJSON_Parse(out);
    free(out);
    free(err);
    snprintf(args, sizeof args, "mesh " DESIGN " -o %s --json", msh);
    assert_int_equal(vcoil(args, &out, &err), 0);
    cJSON *j1 = cJSON_Parse(out);
    double ratio = num(j2, "triangles") / num(j1, "triangles");
    assert_true(ratio > 2.5 && ratio < 5.0);
    cJSON_Delete(j1);
    cJSON_Delete(j2);
    unlink(msh);
    free(out);
    free(err);
    assert_int_equal(vcoil("mesh " DESIGN " -o /tmp/x.msh --symmetry eighth", &out, &err), 1);
    free(out);
    free(err);
    assert_int_equal(vcoil("mesh " DESIGN " -o /nonexistent/x.msh", &out, &err), 2);
    free(out);
    free(err);
}

/* The FEM gap field is below the ideal-iron circuit value (leakage, saturation),
 * the Lorentz and Maxwell-stress forces agree, Kf = F / I, and the quarter and
 * half models give the same force. */
static void test_fem_command(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(vcoil("fem " DESIGN " --current 1A --json", &out, &err), 0);
    cJSON *q = cJSON_Parse(out);
    assert_non_null(q);
    free(out);
    free(err);
    assert_true(num(q, "residual") < 1e-9);
    assert_true(num(q, "newton_iterations") >= 2 && num(q, "newton_iterations") <= 30);
    double Bm = num(q, "B_gap_mean_T"), Ba = num(q, "B_gap_analytic_T");
    assert_true(Bm > 0.5 * Ba && Bm < Ba);
    assert_true(vc_test_reldiff(num(q, "force_N"), num(q, "force_stress_N")) < 0.01);
    assert_true(vc_test_reldiff(num(q, "Kf_N_per_A"), num(q, "force_N") / 1.0) < 1e-12);
    /* with N turns in the mean field the force is near 2 N l B_mean (fringing aside) */
    assert_true(vc_test_reldiff(num(q, "Kf_N_per_A"), 2 * 218 * 0.1 * Bm) < 0.05);
    assert_true(num(q, "B_wall_mid_T") > 1.0 && num(q, "B_iron_far_max_T") >= num(q, "B_wall_mid_T"));
    assert_true(num(q, "L_H") > 0 && vc_test_reldiff(num(q, "L_H"), num(q, "L_energy_H")) < 0.02);
    assert_int_equal(vcoil("fem " DESIGN " --current 1A --symmetry half --json", &out, &err), 0);
    cJSON *h = cJSON_Parse(out);
    free(out);
    free(err);
    assert_true(vc_test_reldiff(num(h, "force_N"), num(q, "force_N")) < 0.01);
    assert_true(vc_test_reldiff(num(h, "B_gap_mean_T"), num(q, "B_gap_mean_T")) < 0.01);
    cJSON_Delete(q);
    cJSON_Delete(h);
    assert_int_equal(vcoil("fem " DESIGN " --position 2mm", &out, &err), 1);
    assert_non_null(strstr(err, "--symmetry half"));
    free(out);
    free(err);
    assert_int_equal(vcoil("fem " DESIGN " --set iron.material=nonexistent", &out, &err), 2);
    assert_non_null(strstr(err, "nonexistent"));
    free(out);
    free(err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mesh_command),
        cmocka_unit_test(test_fem_command),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
