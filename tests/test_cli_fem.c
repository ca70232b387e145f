/* test_cli_fem.c - `vcoil mesh` and `vcoil fem` end to end: files that read back,
 * JSON keys (docs/architecture.md), and physics the numbers must obey. */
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

#include "core/csv.h"
#include "mesh/mesh.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"
/* the coil at the field's centre at rest, where the quarter model holds it */
#define CENTRED DESIGN " --set coil.rest_offset=0"

static void test_mesh_command(void **state)
{
    (void)state;
    char msh[128], vtu[128], args[512], *out, *err;
    snprintf(msh, sizeof msh, "/tmp/vctest_%ld.msh", (long)getpid());
    snprintf(vtu, sizeof vtu, "/tmp/vctest_%ld.vtu", (long)getpid());
    snprintf(args, sizeof args, "mesh " DESIGN " -o %s --vtk %s --json", msh, vtu);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    vc_mesh *m = NULL;
    vc_error e;
    assert_int_equal(vc_mesh_read_msh(msh, &m, &e), VC_OK);
    assert_int_equal(m->n_nodes, (int)vc_test_json_num(j, "nodes"));
    assert_int_equal(m->n_tri, (int)vc_test_json_num(j, "triangles"));
    assert_true(vc_test_json_num(j, "min_angle_deg") > 20.0);
    assert_int_equal(access(vtu, R_OK), 0);
    vc_mesh_free(&m);
    cJSON_Delete(j);
    unlink(msh);
    unlink(vtu);
    free(out);
    free(err);
    /* a finer mesh on request: size_scale 0.5 gives about 4x the triangles */
    snprintf(args, sizeof args, "mesh " DESIGN " -o %s --json --set fem.size_scale=0.5", msh);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j2 = cJSON_Parse(out);
    free(out);
    free(err);
    snprintf(args, sizeof args, "mesh " DESIGN " -o %s --json", msh);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j1 = cJSON_Parse(out);
    double ratio = vc_test_json_num(j2, "triangles") / vc_test_json_num(j1, "triangles");
    assert_true(ratio > 2.5 && ratio < 5.0);
    cJSON_Delete(j1);
    cJSON_Delete(j2);
    unlink(msh);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("mesh " DESIGN " -o /tmp/x.msh --symmetry eighth", &out, &err), 1);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("mesh " DESIGN " -o /nonexistent/x.msh", &out, &err), 2);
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
    assert_int_equal(vc_test_vcoil_run("fem " CENTRED " --current 1A --json", &out, &err), 0);
    cJSON *q = cJSON_Parse(out);
    assert_non_null(q);
    free(out);
    free(err);
    assert_true(vc_test_json_num(q, "residual") < 1e-9);
    assert_true(vc_test_json_num(q, "newton_iterations") >= 2 && vc_test_json_num(q, "newton_iterations") <= 30);
    double Bm = vc_test_json_num(q, "B_gap_mean_T"), Ba = vc_test_json_num(q, "B_gap_analytic_T");
    assert_true(Bm > 0.5 * Ba && Bm < Ba);
    assert_true(vc_test_reldiff(vc_test_json_num(q, "force_N"), vc_test_json_num(q, "force_stress_N")) < 0.01);
    assert_true(vc_test_reldiff(vc_test_json_num(q, "Kf_planar_N_per_A"), vc_test_json_num(q, "force_N") / 1.0) < 1e-12);
    /* with N turns in the mean field the force is near 2 N l B_mean (fringing aside) */
    assert_true(vc_test_reldiff(vc_test_json_num(q, "Kf_planar_N_per_A"), 2 * 218 * 0.1 * Bm) < 0.05);
    /* Kf_N_per_A has the end effect along the key (the planar one times the factor) */
    assert_true(vc_test_reldiff(vc_test_json_num(q, "Kf_N_per_A"),
                                vc_test_json_num(q, "Kf_planar_N_per_A") *
                                    vc_test_json_num(q, "Kf_end_factor")) < 1e-12);
    assert_true(vc_test_json_num(q, "B_wall_mid_T") > 1.0 && vc_test_json_num(q, "B_iron_far_max_T") >= vc_test_json_num(q, "B_wall_mid_T"));
    assert_true(vc_test_json_num(q, "L_H") > 0 && vc_test_reldiff(vc_test_json_num(q, "L_H"), vc_test_json_num(q, "L_energy_H")) < 0.02);
    assert_int_equal(vc_test_vcoil_run("fem " CENTRED " --current 1A --symmetry half --json", &out, &err), 0);
    cJSON *h = cJSON_Parse(out);
    free(out);
    free(err);
    assert_true(vc_test_reldiff(vc_test_json_num(h, "force_N"), vc_test_json_num(q, "force_N")) < 0.01);
    assert_true(vc_test_reldiff(vc_test_json_num(h, "B_gap_mean_T"), vc_test_json_num(q, "B_gap_mean_T")) < 0.01);
    cJSON_Delete(q);
    cJSON_Delete(h);
    /* off the centre the quarter model asked for is refused; the design's quarter gives way
     * to the half model, the coil at --position + coil.rest_offset from the centre */
    assert_int_equal(vc_test_vcoil_run("fem " CENTRED " --position 2mm --symmetry quarter", &out, &err), 1);
    assert_non_null(strstr(err, "--symmetry half"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --set fem.size_scale=2 --position 2mm --json", &out,
                                       &err), 0);
    q = cJSON_Parse(out);
    assert_string_equal(cJSON_GetObjectItem(q, "symmetry")->valuestring, "half");
    assert_true(fabs(vc_test_json_num(q, "position_m") - 2e-3) < 1e-15);
    assert_true(fabs(vc_test_json_num(q, "position_centre_m") -
                     (2e-3 + vc_test_json_num(q, "rest_offset_m"))) < 1e-15);
    cJSON_Delete(q);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --set iron.material=nonexistent", &out, &err), 2);
    assert_non_null(strstr(err, "nonexistent"));
    free(out);
    free(err);
}

/* The iron-thickness sweep: each row is the single solve at that value (two paths to
 * the same numbers), thicker iron carries the magnet's flux at a lower |B| while the
 * gap field rises towards its ideal-iron value, and the CSV holds the table. */
static void test_fem_sweep(void **state)
{
    (void)state;
    char csv[128], args[512], *out, *err;
    snprintf(csv, sizeof csv, "/tmp/vctest_femsweep_%ld.csv", (long)getpid());
    snprintf(args, sizeof args,
             "fem " DESIGN " --set fem.size_scale=2 --sweep iron.thickness=4mm:12mm:3 --csv %s --json", csv);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    const cJSON *pts = cJSON_GetObjectItem(j, "points");
    assert_int_equal(cJSON_GetArraySize(pts), 3);
    double prev_gap = 0, prev_wall = INFINITY;
    for (int i = 0; i < 3; i++) {
        const cJSON *pt = cJSON_GetArrayItem(pts, i);
        double t = vc_test_json_num(pt, "value_si");
        assert_true(fabs(t - (4 + 4 * i) * 1e-3) < 1e-15);
        double gap = vc_test_json_num(pt, "B_gap_mean_T"), wall = vc_test_json_num(pt, "B_wall_mid_T");
        assert_true(gap > prev_gap && wall < prev_wall);
        prev_gap = gap;
        prev_wall = wall;
        char one[512], *o1, *e1;
        snprintf(one, sizeof one, "fem " DESIGN " --set fem.size_scale=2 --set iron.thickness=%.17g --json", t);
        assert_int_equal(vc_test_vcoil_run(one, &o1, &e1), 0);
        cJSON *s1 = cJSON_Parse(o1);
        assert_non_null(s1);
        assert_true(vc_test_reldiff(vc_test_json_num(s1, "B_gap_mean_T"), gap) < 1e-12);
        assert_true(vc_test_reldiff(vc_test_json_num(s1, "B_iron_far_max_T"),
                                    vc_test_json_num(pt, "B_iron_far_max_T")) < 1e-12);
        assert_true(vc_test_reldiff(vc_test_json_num(s1, "Kf_planar_N_per_A"), vc_test_json_num(pt, "Kf_N_per_A")) < 1e-12);
        cJSON_Delete(s1);
        free(o1);
        free(e1);
    }
    double wall12 = vc_test_json_num(cJSON_GetArrayItem(pts, 2), "B_wall_mid_T");
    /* 4 mm of iron saturates (well above 2 T across the wall); 12 mm does not */
    assert_true(vc_test_json_num(cJSON_GetArrayItem(pts, 0), "B_wall_mid_T") > 2.0);
    assert_true(vc_test_json_num(cJSON_GetArrayItem(pts, 2), "B_wall_mid_T") < 1.8);
    cJSON_Delete(j);
    free(out);
    free(err);
    vc_csv *tab = NULL;
    vc_error e;
    assert_int_equal(vc_csv_read(csv, &tab, &e), VC_OK);
    assert_int_equal(tab->n_rows, 3);
    int ct = vc_csv_col(tab, "iron_thickness_m"), cw = vc_csv_col(tab, "B_wall_mid_T");
    assert_true(ct >= 0 && cw >= 0);
    assert_true(vc_test_reldiff(vc_csv_at(tab, 2, ct), 12e-3) < 1e-15);
    assert_true(vc_test_reldiff(vc_csv_at(tab, 2, cw), wall12) < 1e-15);
    vc_csv_free(&tab);
    unlink(csv);
    /* one solve's VTK has no meaning for a sweep; a bad key is named */
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --sweep iron.thickness=4mm:12mm:3 --vtk /tmp/x.vtu", &out, &err), 1);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --sweep iron.nosuch=4mm:12mm:3", &out, &err), 1);
    assert_non_null(strstr(err, "iron.nosuch"));
    free(out);
    free(err);
}

/* Kf over the stroke: at the centre the coupled half-model Kf equals the magnets-only
 * quarter model's (a small current hardly changes the iron), the profile is even in x
 * for the symmetric device and falls away from the centre, Lorentz and Maxwell stress
 * agree at every position, and the CSV it writes gives `vcoil fit kfx` the same 82 %
 * stroke limit as the command's own interpolation (two methods). */
static void test_fem_stroke(void **state)
{
    (void)state;
    char csv[128], args[512], *out, *err;
    snprintf(csv, sizeof csv, "/tmp/vctest_stroke_%ld.csv", (long)getpid());
    /* x is from rest: -6..6 mm about the field's centre is -6..6 mm minus the offset (the
     * shipped mesh: at fem.size_scale 2 the stress and Lorentz forces part by 0.7 % at one
     * position of the 22 mm magnets) */
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --set fem.size_scale=2 --json", &out, &err), 0);
    cJSON *q = cJSON_Parse(out);
    double off = vc_test_json_num(q, "rest_offset_m");
    cJSON_Delete(q);
    free(out);
    free(err);
    snprintf(args, sizeof args,
             "fem " DESIGN " --stroke %.17gmm:%.17gmm:9 --csv %s --json",
             (-6e-3 - off) * 1e3, (6e-3 - off) * 1e3, csv);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    free(out);
    free(err);
    assert_true(vc_test_json_num(j, "rest_offset_m") == off);
    const cJSON *pts = cJSON_GetObjectItem(j, "points");
    assert_int_equal(cJSON_GetArraySize(pts), 9);
    double kf[9];
    for (int i = 0; i < 9; i++) {
        const cJSON *pt = cJSON_GetArrayItem(pts, i);
        assert_true(fabs(vc_test_json_num(pt, "x_m") - (-6e-3 - off + 1.5e-3 * i)) < 1e-12);
        assert_true(fabs(vc_test_json_num(pt, "x_centre_m") - (-6e-3 + 1.5e-3 * i)) < 1e-12);
        kf[i] = vc_test_json_num(pt, "Kf_N_per_A");
        assert_true(vc_test_reldiff(vc_test_json_num(pt, "F_N"), vc_test_json_num(pt, "F_stress_N")) < 5e-3);
    }
    for (int i = 0; i < 4; i++) {
        assert_true(vc_test_reldiff(kf[i], kf[8 - i]) < 2e-3);
        assert_true(kf[i] < kf[i + 1]);
    }
    /* the centre (x = -offset from rest) in the design's quarter model */
    snprintf(args, sizeof args, "fem " DESIGN " --position %.17gmm --json", -off * 1e3);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    q = cJSON_Parse(out);
    assert_non_null(q);
    assert_string_equal(cJSON_GetObjectItem(q, "symmetry")->valuestring, "quarter");
    assert_true(vc_test_reldiff(vc_test_json_num(q, "Kf_planar_N_per_A"), kf[4]) < 1e-3);
    cJSON_Delete(q);
    free(out);
    free(err);
    double lim = vc_test_json_num(j, "x_limit_hi_m");
    cJSON_Delete(j);
    snprintf(args, sizeof args, "fit kfx %s --json", csv);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(fabs(vc_test_json_num(j, "x_limit_hi_m") - lim) < 0.1e-3);
    cJSON_Delete(j);
    free(out);
    free(err);
    unlink(csv);
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --stroke -6mm:6mm:9 --symmetry quarter", &out, &err), 1);
    assert_non_null(strstr(err, "--symmetry half"));
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --stroke 6mm:-6mm:9", &out, &err), 1);
    free(out);
    free(err);
}

/* A row of keys through the CLI: the per-key table holds the keys mirror-symmetric,
 * the middle key's figures are the headline ones, and the keys' Kf add up to the
 * row's (all coils in series) - the per-key Lorentz forces partition the whole. */
static void test_fem_row(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --set fem.size_scale=2 --set fem.keys=3 --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_int_equal((int)vc_test_json_num(j, "n_keys"), 3);
    const cJSON *ks = cJSON_GetObjectItem(j, "keys");
    assert_int_equal(cJSON_GetArraySize(ks), 3);
    double sum = 0, kf[3];
    for (int k = 0; k < 3; k++) {
        kf[k] = vc_test_json_num(cJSON_GetArrayItem(ks, k), "Kf_N_per_A");
        sum += kf[k];
    }
    assert_true(vc_test_reldiff(kf[0], kf[2]) < 1e-9);
    assert_true(kf[0] > kf[1]); /* the end keys see more of the walls' flux */
    assert_true(vc_test_reldiff(kf[1], vc_test_json_num(j, "Kf_N_per_A")) < 1e-12);
    assert_true(vc_test_reldiff(sum, vc_test_json_num(j, "Kf_lorentz_N_per_A")) < 1e-9);
    assert_true(strstr(err, "a row of 3 keys") != NULL);
    cJSON_Delete(j);
    free(out);
    free(err);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mesh_command),
        cmocka_unit_test(test_fem_command),
        cmocka_unit_test(test_fem_sweep),
        cmocka_unit_test(test_fem_stroke),
        cmocka_unit_test(test_fem_row),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
