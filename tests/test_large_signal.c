/* test_large_signal.c - Bl(x, i), Le(x, i), the reluctance force and Klippel's limits
 * of `vcoil fem --stroke` / `--current-sweep` for both kinds (docs/fem.md,
 * "Large-signal parameters"). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "core/csv.h"
#include "testutil.h"

static vc_design_file *load(const char *path, const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load(path, sets, n, &df, &err) != VC_OK)
        fail_msg("load %s: %s", path, err.msg);
    return df;
}

/* Synthetic samples with known answers (-+1.2 mm): Bl = 1 - (x - 0.3 mm)^2 / (4 mm)^2,
 * Le = L0 (1 + x / 10 mm). X_Bl solves Bl(x) = 0.82 Bl(0): x = 0.3 mm -+ sqrt((1 - 0.82 Bl(0)) 16 mm^2);
 * X_L where |Le/Le(0) - 1| = 0.1: -+1 mm; the symmetry point of the parabola is its
 * vertex, 0.3 mm (linear Le: exact; the parabola's crossings within 1e-3 mm). The
 * reluctance force of L = L0 (1 + x / 10 mm) at 2 A is 2 L0 / 10 mm exactly. */
static void test_klippel_synthetic(void **state)
{
    (void)state;
    enum { N = 201 };
    double x[N], bl[N], le[N], i2[N], F[N];
    for (int k = 0; k < N; k++) {
        x[k] = -1.2e-3 + 1.2e-5 * k;
        double u = (x[k] - 0.3e-3) / 4e-3;
        bl[k] = 1 - u * u;
        le[k] = 1e-3 * (1 + x[k] / 10e-3);
        i2[k] = 2.0;
    }
    int i0 = 100;
    vc_app_klippel kl;
    vc_app_klippel_limits(x, bl, le, N, i0, &kl);
    double b0 = bl[i0], h = sqrt((1 - 0.82 * b0) * 16e-6);
    printf("# X_Bl %g / %g mm (want %g / %g: beyond), X_L %g / %g mm, x_sym %.6f mm\n",
           kl.X_Bl_lo_m * 1e3, kl.X_Bl_hi_m * 1e3, (0.3e-3 - h) * 1e3, (0.3e-3 + h) * 1e3,
           kl.X_L_lo_m * 1e3, kl.X_L_hi_m * 1e3, kl.x_sym_m * 1e3);
    assert_true(isnan(kl.X_Bl_lo_m) && isnan(kl.X_Bl_hi_m)); /* 0.3 -+ 1.7 mm: outside */
    assert_true(fabs(kl.X_L_lo_m + 1e-3) < 1e-7 && fabs(kl.X_L_hi_m - 1e-3) < 1e-7);
    assert_true(fabs(kl.x_sym_m - 0.3e-3) < 1e-7);
    vc_app_reluctance_force(x, le, i2, N, F);
    for (int k = 0; k < N; k++)
        assert_true(fabs(F[k] - 0.5 * 4 * 1e-3 / 10e-3) < 1e-9);
    /* a wider sweep reaches X_Bl */
    for (int k = 0; k < N; k++) {
        x[k] = -4e-3 + 4e-5 * k;
        double u = (x[k] - 0.3e-3) / 4e-3;
        bl[k] = 1 - u * u;
    }
    vc_app_klippel_limits(x, bl, NULL, N, i0, &kl);
    b0 = bl[i0];
    h = sqrt((1 - 0.82 * b0) * 16e-6);
    assert_true(fabs(kl.X_Bl_lo_m - (0.3e-3 - h)) < 1e-6 && fabs(kl.X_Bl_hi_m - (0.3e-3 + h)) < 1e-6);
    assert_true(isnan(kl.X_L_lo_m));
}

/* round_msl with the former 4 mm back plate of 1010 (its bottom saturates; the shipped
 * 7 mm plate of 9SMnPb28 does not: there the secant is only 1.4 % off and the
 * incremental 0.4 %): the reluctance force of the stroke at x = 0,
 * (1/2) i^2 dLe/dx with the small-signal Le = dpsi/di at 0 A, against the even part
 * of the coupled force, (F(i) + F(-i)) / 2 at -+3 A from the current sweep: within 5 %
 * (the coenergy's i^2 term; higher orders are left), where the frozen secant L
 * gives more than 15 % too much (the 21 %). The current sweep's Le(i) is the
 * stroke's Le(x, i) at the same point; Bl(x, i) = F / i. */
static void test_round_reluctance(void **state)
{
    (void)state;
    const char *sat[] = {"round.cup_bottom=4mm", "iron.material=1010"};
    vc_design_file *df = load("data/designs/round_msl.ini", sat, 2);
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.fem.current_A = 3.0;
    so.x_from_m = -1e-3;
    so.x_to_m = 1e-3;
    so.steps = 3;
    vc_app_round_stroke_result *s = malloc(sizeof *s);
    vc_app_round_current_result *c = malloc(sizeof *c);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_round_stroke(&df->d, &so, s, &err) != VC_OK)
        fail_msg("stroke: %s", err.msg);
    vc_app_fem_opts o;
    vc_app_fem_opts_default(&o);
    if (vc_app_current_sweep(&df->d, &o, -3.0, 3.0, 3, NULL, c, &err) != VC_OK)
        fail_msg("current sweep: %s", err.msg);
    double even = 0.5 * (c->F_N[0] + c->F_N[2]);
    double sec = 0.5 * 9 * (s->L_secant_H[2] - s->L_secant_H[0]) / 2e-3;
    printf("# round_msl x = 0, 3 A: even part of F(i) %.4f N; (1/2) i^2 dLe/dx %.4f N (%+.1f %%), "
           "with the secant L %.4f N (%+.1f %%)\n",
           even, s->F_rel_N[1], 100 * (s->F_rel_N[1] / even - 1), sec, 100 * (sec / even - 1));
    assert_true(fabs(s->F_rel_N[1] / even - 1) < 0.05);
    assert_true(sec / even - 1 > 0.15);
    assert_true(fabs(c->Le_H[2] / s->Le_i_H[1] - 1) < 1e-9);
    assert_true(fabs(c->Le_H[1] / s->Le_H[1] - 1) < 1e-9);
    assert_true(fabs(s->Bl_i_N_per_A[1] - c->Bl_eff_N_per_A[2]) < 1e-9);
    free(s);
    free(c);
    vc_design_free(&df);
}

/* The flat kind (grand_key, mirror-symmetric in y): Kf(x) and Le(x) over -+5 mm are
 * even, so the symmetry point is within 0.02 mm of 0 and X_Bl -+ alike; Le(x) is
 * the incremental, below the secant; the current sweep's odd part F(i)/i is the
 * magnets' Kf within 0.5 % (armature reaction) and its Le(i) equal at -+i. */
static void test_flat(void **state)
{
    (void)state;
    vc_design_file *df = load("data/designs/grand_key.ini", NULL, 0);
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.x_from_m = -5e-3;
    so.x_to_m = 5e-3;
    so.steps = 11;
    vc_app_stroke_result *s = malloc(sizeof *s);
    vc_app_round_current_result *c = malloc(sizeof *c);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_stroke(&df->d, &so, s, &err) != VC_OK)
        fail_msg("stroke: %s", err.msg);
    const vc_app_klippel *k = &s->klippel;
    printf("# grand_key: X_Bl %.3f / %.3f mm, x_sym %.4f mm, Le(0) %.4f mH (secant %.4f), "
           "Le(-+5 mm) %.4f / %.4f mH\n",
           k->X_Bl_lo_m * 1e3, k->X_Bl_hi_m * 1e3, k->x_sym_m * 1e3, s->Le_H[5] * 1e3,
           s->L_secant_H[5] * 1e3, s->Le_H[0] * 1e3, s->Le_H[10] * 1e3);
    assert_true(fabs(k->x_sym_m) < 2e-5 && fabs(k->X_Bl_lo_m + k->X_Bl_hi_m) < 2e-5);
    assert_true(k->X_Bl_hi_m > 3e-3 && k->X_Bl_hi_m < 5e-3);
    assert_true(fabs(s->Le_H[0] / s->Le_H[10] - 1) < 5e-3 && s->Le_H[5] < s->L_secant_H[5]);
    vc_app_fem_opts o;
    vc_app_fem_opts_default(&o);
    if (vc_app_current_sweep(&df->d, &o, -2.0, 2.0, 3, NULL, c, &err) != VC_OK)
        fail_msg("current sweep: %s", err.msg);
    double odd = 0.5 * (c->F_N[2] - c->F_N[0]) / 2.0;
    printf("# grand_key F(i): odd part / i %.4f N/A, magnets' Kf %.4f N/A, Le(-+2 A) %.5f / "
           "%.5f mH\n", odd, c->Bl0_N_per_A, c->Le_H[0] * 1e3, c->Le_H[2] * 1e3);
    assert_true(fabs(odd / c->Bl0_N_per_A - 1) < 5e-3);
    assert_true(fabs(c->Le_H[0] / c->Le_H[2] - 1) < 1e-3);
    free(s);
    free(c);
    vc_design_free(&df);
}

/* `fem --stroke ... --current-sweep ...` on both kinds: one stroke per current, each
 * with X_Bl, X_L and the symmetry point, the JSON a list of them. */
static void test_cli_map(void **state)
{
    (void)state;
    char *out = NULL, *err = NULL;
    assert_int_equal(vc_test_vcoil_run("fem data/designs/grand_key.ini --stroke -5mm:5mm:11 "
                                       "--current-sweep 1A:2A:2 --json", &out, &err), 0);
    assert_non_null(strstr(err, "X_Bl") && strstr(err, "X_L") ? err : NULL);
    cJSON *j = cJSON_Parse(out);
    const cJSON *a = cJSON_GetObjectItem(j, "currents");
    assert_int_equal(cJSON_GetArraySize(a), 2);
    assert_true(fabs(vc_test_json_num(cJSON_GetArrayItem(a, 1), "current_A") - 2.0) < 1e-12);
    cJSON_Delete(j);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("fem data/designs/round_msl.ini --stroke -4mm:4mm:3 "
                                       "--current-sweep 0A:3A:2", &out, &err), 0);
    assert_non_null(strstr(out, "symmetry point of Bl(x)"));
    free(out);
    free(err);
}

/* The F(i) table of both kinds comes from one writer: the kind's word for F / i, every
 * value read back bit for bit (%.17g). */
static void test_current_csv(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_fi_XXXXXX", path[200];
    assert_non_null(mkdtemp(dir));
    for (int flat = 0; flat < 2; flat++) {
        snprintf(path, sizeof path, "%s/fi%d.csv", dir, flat); /* a file read is an input */
        vc_app_round_current_result r;
        memset(&r, 0, sizeof r);
        r.flat = flat;
        r.n = 3;
        for (int k = 0; k < r.n; k++) {
            r.i_A[k] = 0.5 + k / 3.0;
            r.F_N[k] = 7.1 * r.i_A[k] + 1e-3 * k * k;
            r.F_stress_N[k] = 1.01 * r.F_N[k];
            r.Bl_eff_N_per_A[k] = r.F_N[k] / r.i_A[k];
            r.Le_H[k] = 3e-3 - 1e-5 * k;
        }
        vc_error err;
        vc_error_clear(&err);
        if (vc_app_current_csv(path, &r, &err) != VC_OK)
            fail_msg("%s", err.msg);
        vc_csv *t = NULL;
        assert_int_equal(vc_csv_read(path, &t, &err), VC_OK);
        int c4 = vc_csv_col(t, flat ? "Kf_eff_N_per_A" : "Bl_eff_N_per_A");
        assert_true(c4 >= 0 && vc_csv_col(t, flat ? "Bl_eff_N_per_A" : "Kf_eff_N_per_A") < 0);
        assert_int_equal(t->n_rows, 3);
        for (int k = 0; k < r.n; k++) {
            assert_true(vc_csv_at(t, k, vc_csv_col(t, "i_A")) == r.i_A[k]);
            assert_true(vc_csv_at(t, k, vc_csv_col(t, "F_N")) == r.F_N[k]);
            assert_true(vc_csv_at(t, k, vc_csv_col(t, "F_stress_N")) == r.F_stress_N[k]);
            assert_true(vc_csv_at(t, k, c4) == r.Bl_eff_N_per_A[k]);
            assert_true(vc_csv_at(t, k, vc_csv_col(t, "Le_H")) == r.Le_H[k]);
        }
        vc_csv_free(&t);
    }
    assert_int_equal(vc_test_rmtree(dir), 0);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_klippel_synthetic),
        cmocka_unit_test(test_current_csv),
        cmocka_unit_test(test_round_reluctance),
        cmocka_unit_test(test_flat),
        cmocka_unit_test(test_cli_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
