/* test_cli_fem_sizing.c - the FEM figures issue 11 added to the commands (reduced
 * mesh): `fem` prints the inductance with the end turns and dpsi/di; `fem --sweep
 * iron.thickness` gains the ratio to ideal iron and the walls for 90/95/98 %;
 * `size --sweep key.width=... --field fem` gives the FEM-confirmed trade-off. */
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

#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

static cJSON *vcoil_json(const char *args)
{
    char *out = NULL, *err = NULL;
    int rc = vc_test_vcoil_run(args, &out, &err);
    if (rc != 0)
        fail_msg("vcoil %s: exit %d: %s", args, rc, err ? err : "");
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    free(out);
    free(err);
    return j;
}

/* L with the end turns: the sums the keys promise, the end term in air positive and
 * small against the iron's active-length L, dpsi/di close to the secant L at 12 mm
 * iron (docs/fem.md: -0.03 %) and lower at 2 mm where the iron saturates. */
static void test_fem_inductance_keys(void **state)
{
    (void)state;
    /* the coil at the field's centre, the design's quarter model */
    cJSON *j = vcoil_json("fem " DESIGN " --set fem.size_scale=2 --set coil.rest_offset=0 --json");
    double L = vc_test_json_num(j, "L_H"), Le = vc_test_json_num(j, "L_end_H");
    double Lt = vc_test_json_num(j, "L_total_H"), Li = vc_test_json_num(j, "L_incremental_H");
    double Lit = vc_test_json_num(j, "L_incremental_total_H");
    assert_true(fabs(Lt - (L + Le)) < 1e-12 && fabs(Lit - (Li + Le)) < 1e-12);
    assert_true(Le > 0 && Le < 0.2 * L);
    assert_true(fabs(Li / L - 1) < 2e-3);
    /* the quarter model's magnets' linkage is 0 exactly; the coil's is L i */
    assert_true(vc_test_json_num(j, "flux_linkage_magnet_Wb") == 0);
    cJSON_Delete(j);
    j = vcoil_json("fem " DESIGN " --set fem.size_scale=2 --set iron.thickness=2mm --current 1 --json");
    assert_true(vc_test_json_num(j, "L_incremental_H") < vc_test_json_num(j, "L_H"));
    cJSON_Delete(j);
}

/* The ratio column is the gap field over ideal iron's; each 90/95/98 % wall lies
 * between the two swept walls whose ratios bracket the target, and thicker for a
 * higher target. */
static void test_fem_sweep_iron_ratio(void **state)
{
    (void)state;
    cJSON *j = vcoil_json("fem " DESIGN " --sweep iron.thickness=2mm:12mm:6 --set fem.size_scale=2 --json");
    double Bi = vc_test_json_num(j, "B_gap_mean_ideal_T");
    cJSON *pts = cJSON_GetObjectItem(j, "points");
    int n = cJSON_GetArraySize(pts);
    assert_int_equal(n, 6);
    double t[6], q[6];
    for (int i = 0; i < n; i++) {
        cJSON *p = cJSON_GetArrayItem(pts, i);
        t[i] = vc_test_json_num(p, "value_si");
        q[i] = vc_test_json_num(p, "ratio_to_ideal");
        assert_true(fabs(q[i] - vc_test_json_num(p, "B_gap_mean_T") / Bi) < 1e-12);
        assert_true(q[i] < 1 + 1e-4); /* real iron never beats ideal iron */
    }
    const char *keys[3] = {"thickness_90_m", "thickness_95_m", "thickness_98_m"};
    const double target[3] = {0.90, 0.95, 0.98};
    double prev = 0;
    for (int k = 0; k < 3; k++) {
        double w = vc_test_json_num(j, keys[k]);
        int found = 0;
        for (int i = 0; i + 1 < n; i++)
            if (q[i] < target[k] && q[i + 1] >= target[k]) {
                assert_true(w > t[i] && w <= t[i + 1]);
                found = 1;
            }
        assert_true(found);
        assert_true(w > prev);
        prev = w;
    }
    cJSON_Delete(j);
}

/* The walls for 90/95/98 % of ideal iron do not depend on the sweep's grid: two grids
 * (10 and 4 points, so different brackets) give the same root to the search's tolerance
 * (root_xtol_m, each root within it of a sign change), and the FEM solved at the root
 * (vcoil fem --set iron.thickness=t) gives the target ratio to within the ratio's slope
 * (the bracket's secant, doubled for the curvature) times that tolerance. The iron mass
 * is the two walls' 2 t h_iron l_iron density. */
static void test_fem_sweep_iron_root_grid(void **state)
{
    (void)state;
    const char *grid[2] = {"2mm:20mm:10", "2mm:20mm:4"};
    const double target[3] = {0.90, 0.95, 0.98};
    double t[2][3], Bi = 0, xtol = 0, slope[3] = {0};
    for (int g = 0; g < 2; g++) {
        char args[300];
        snprintf(args, sizeof args, "fem " DESIGN " --sweep iron.thickness=%s --set fem.size_scale=2 --json",
                 grid[g]);
        cJSON *j = vcoil_json(args);
        Bi = vc_test_json_num(j, "B_gap_mean_ideal_T");
        xtol = vc_test_json_num(j, "root_xtol_m");
        cJSON *ts = cJSON_GetObjectItem(j, "thickness_targets"), *pts = cJSON_GetObjectItem(j, "points");
        assert_int_equal(cJSON_GetArraySize(ts), 3);
        for (int k = 0; k < 3; k++) {
            cJSON *q = cJSON_GetArrayItem(ts, k);
            t[g][k] = vc_test_json_num(q, "thickness_m");
            assert_true(fabs(vc_test_json_num(q, "ratio") - target[k]) < 1e-15);
            assert_non_null(strstr(cJSON_GetObjectItem(q, "ending")->valuestring, "converged"));
            /* 2 walls x t x 47 mm x 100 mm x 7870 kg/m3 (grand_key.ini) */
            assert_true(fabs(vc_test_json_num(q, "iron_mass_kg") - 2 * t[g][k] * 47e-3 * 0.1 * 7870) <
                        1e-9);
            double w = vc_test_json_num(j, k == 0 ? "thickness_90_m" : k == 1 ? "thickness_95_m" : "thickness_98_m");
            assert_true(w == t[g][k]);
            if (g == 1) /* the coarse grid's bracket: its secant slope */
                for (int i = 0; i + 1 < cJSON_GetArraySize(pts); i++) {
                    cJSON *a = cJSON_GetArrayItem(pts, i), *b = cJSON_GetArrayItem(pts, i + 1);
                    double ta = vc_test_json_num(a, "value_si"), tb = vc_test_json_num(b, "value_si");
                    double qa = vc_test_json_num(a, "ratio_to_ideal"), qb = vc_test_json_num(b, "ratio_to_ideal");
                    if (qa < target[k] && qb >= target[k])
                        slope[k] = (qb - qa) / (tb - ta);
                }
        }
        cJSON_Delete(j);
    }
    assert_true(xtol > 0 && xtol <= 1e-4);
    for (int k = 0; k < 3; k++) {
        assert_true(fabs(t[0][k] - t[1][k]) <= 2 * xtol);
        assert_true(slope[k] > 0);
        char args[300];
        snprintf(args, sizeof args, "fem " DESIGN " --set fem.size_scale=2 --set iron.thickness=%.17g --json",
                 t[0][k]);
        cJSON *j = vcoil_json(args);
        double ratio = vc_test_json_num(j, "B_gap_mean_T") / Bi;
        printf("# target %.2f: wall %.6f mm (grids %.6f / %.6f mm), ratio at it %.7f, off %.2e "
               "(bound %.2e)\n", target[k], 1e3 * t[0][k], 1e3 * t[0][k], 1e3 * t[1][k], ratio,
               ratio - target[k], 2 * slope[k] * xtol);
        assert_true(fabs(ratio - target[k]) <= 2 * slope[k] * xtol);
        cJSON_Delete(j);
    }
}

/* Two key widths with the FEM in the loop: every point converged with its KKT
 * residual (below 5e-3: the loop ends at the FEM's resolution when a rejected step
 * predicts less than E_j's noise, which Kf(x)'s grid, each position meshed anew, puts
 * near 1e-4; measured 2.7e-3 and 9.7e-4), the FEM's E_j above the analytic one (the
 * FEM's Kf is lower), and the wider key (thicker magnets) cheaper under the FEM too. */
static void test_size_sweep_field_fem(void **state)
{
    (void)state;
    char png[256], args[600];
    snprintf(png, sizeof png, "/tmp/vctest_fsweep_%ld.png", (long)getpid());
    snprintf(args, sizeof args,
             "size " DESIGN " --sweep key.width=12mm:17mm:2 --field fem --set fem.size_scale=2 --plot %s --json", png);
    cJSON *j = vcoil_json(args);
    cJSON *pts = cJSON_GetObjectItem(j, "points");
    assert_int_equal(cJSON_GetArraySize(pts), 2);
    double e[2];
    for (int i = 0; i < 2; i++) {
        cJSON *p = cJSON_GetArrayItem(pts, i), *f = cJSON_GetObjectItem(p, "fem");
        assert_true(cJSON_IsTrue(cJSON_GetObjectItem(f, "converged")));
        assert_true(vc_test_json_num(f, "kkt_residual") < 5e-3);
        e[i] = vc_test_json_num(f, "E_j_J");
        assert_true(e[i] > vc_test_json_num(p, "E_j_J"));
        assert_true(vc_test_json_num(f, "kf_ratio") < 1);
    }
    assert_true(e[1] < e[0]);
    assert_true(access(png, F_OK) == 0);
    unlink(png);
    cJSON_Delete(j);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fem_inductance_keys),
        cmocka_unit_test(test_fem_sweep_iron_ratio),
        cmocka_unit_test(test_fem_sweep_iron_root_grid),
        cmocka_unit_test(test_size_sweep_field_fem),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
