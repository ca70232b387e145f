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
#include "device/device.h"
#include "transient/transient.h"
#include "core/csv.h"
#include "device_testutil.h"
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

/* round_msl with the former 4 mm back plate of 1010: its bottom saturates (the shipped
 * 7 mm plate of 9SMnPb28 does not). */
static vc_design_file *load_saturated(void)
{
    const char *sat[] = {"round.cup_bottom=4mm", "iron.material=1010"};
    return load("data/designs/round_msl.ini", sat, 2);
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
    vc_fem_klippel kl;
    vc_fem_klippel_limits(x, bl, le, N, i0, &kl);
    double b0 = bl[i0], h = sqrt((1 - 0.82 * b0) * 16e-6);
    printf("# X_Bl %g / %g mm (want %g / %g: beyond), X_L %g / %g mm, x_sym %.6f mm\n",
           kl.X_Bl_lo_m * 1e3, kl.X_Bl_hi_m * 1e3, (0.3e-3 - h) * 1e3, (0.3e-3 + h) * 1e3,
           kl.X_L_lo_m * 1e3, kl.X_L_hi_m * 1e3, kl.x_sym_m * 1e3);
    assert_true(isnan(kl.X_Bl_lo_m) && isnan(kl.X_Bl_hi_m)); /* 0.3 -+ 1.7 mm: outside */
    assert_true(fabs(kl.X_L_lo_m + 1e-3) < 1e-7 && fabs(kl.X_L_hi_m - 1e-3) < 1e-7);
    assert_true(fabs(kl.x_sym_m - 0.3e-3) < 1e-7);
    vc_fem_reluctance_force(x, le, i2, N, F);
    for (int k = 0; k < N; k++)
        assert_true(fabs(F[k] - 0.5 * 4 * 1e-3 / 10e-3) < 1e-9);
    /* a wider sweep reaches X_Bl */
    for (int k = 0; k < N; k++) {
        x[k] = -4e-3 + 4e-5 * k;
        double u = (x[k] - 0.3e-3) / 4e-3;
        bl[k] = 1 - u * u;
    }
    vc_fem_klippel_limits(x, bl, NULL, N, i0, &kl);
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
    vc_design_file *df = load_saturated();
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.fem.current_A = 3.0;
    so.x_from_m = -1e-3;
    so.x_to_m = 1e-3;
    so.steps = 3;
    so.remesh = 1; /* each position meshed alone: at x = 0 the current sweep's mesh */
    vc_device_round_stroke_result *s = malloc(sizeof *s);
    vc_device_current_result *c = malloc(sizeof *c);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_round_stroke(&df->d, &so, s, &err) != VC_OK)
        fail_msg("stroke: %s", err.msg);
    if (vc_device_current_sweep(&df->d, 0.0, -3.0, 3.0, 3, NULL, c, &err) != VC_OK)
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

/* The flat kind (grand_key, mirror-symmetric in y, the coil at the field's centre at
 * rest: coil.rest_offset = 0): Kf(x) and Le(x) over -+5 mm are
 * even, so the symmetry point is within 0.02 mm of 0 and X_Bl -+ alike; Le(x) is
 * the incremental, below the secant; the current sweep's odd part F(i)/i is the
 * magnets' Kf within 0.5 % (armature reaction) and its Le(i) equal at -+i. */
static void test_flat(void **state)
{
    (void)state;
    const char *centred[] = {"coil.rest_offset=0"};
    vc_design_file *df = load("data/designs/grand_key.ini", centred, 1);
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.x_from_m = -5e-3;
    so.x_to_m = 5e-3;
    so.steps = 11;
    vc_device_stroke_result *s = malloc(sizeof *s);
    vc_device_current_result *c = malloc(sizeof *c);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_stroke(&df->d, &so, s, &err) != VC_OK)
        fail_msg("stroke: %s", err.msg);
    const vc_fem_klippel *k = &s->klippel;
    printf("# grand_key: X_Bl %.3f / %.3f mm, x_sym %.4f mm, Le(0) %.4f mH (secant %.4f), "
           "Le(-+5 mm) %.4f / %.4f mH\n",
           k->X_Bl_lo_m * 1e3, k->X_Bl_hi_m * 1e3, k->x_sym_m * 1e3, s->Le_H[5] * 1e3,
           s->L_secant_H[5] * 1e3, s->Le_H[0] * 1e3, s->Le_H[10] * 1e3);
    assert_true(fabs(k->x_sym_m) < 2e-5 && fabs(k->X_Bl_lo_m + k->X_Bl_hi_m) < 2e-5);
    assert_true(k->X_Bl_hi_m > 3e-3 && k->X_Bl_hi_m < 5e-3);
    assert_true(fabs(s->Le_H[0] / s->Le_H[10] - 1) < 5e-3 && s->Le_H[5] < s->L_secant_H[5]);
    if (vc_device_current_sweep(&df->d, 0.0, -2.0, 2.0, 3, NULL, c, &err) != VC_OK)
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

/* The plant's L(x, i) from the device (vc_device_l_table) on the saturated round_msl
 * (4 mm 1010 back plate): (1) each entry is dpsi/di: at x = -4 mm (the coil 4 mm up, into
 * the cup: the table's y = +4 mm, the plant's y = -x) and 3 A it equals a
 * central difference of the flux linkage of two nonlinear solves (-+0.1 A) within
 * 0.5 %, and the table shows the saturation the plant must see: L_inc at 3 A is more
 * than 10 % above the one at 0 A there (docs/fem.md: 6.19 against 5.49 mH), and below
 * it at -3 A (the coil's field then adds to the saturation). (2) The transient's use of
 * such a table is test_transient.c (test_l_table); a grid that does not increase is
 * refused here. */
static void test_round_plant_l_table(void **state)
{
    (void)state;
    vc_design_file *df = load_saturated();
    vc_device *dev = vc_test_device(&df->d);
    vc_error err;
    vc_error_clear(&err);
    const double ys[2] = {-4e-3, 4e-3}, is[3] = {-3.0, 0.0, 3.0};
    vc_device_lxi t;
    if (vc_device_l_table(dev, ys, 2, is, 3, &t, &err) != VC_OK)
        fail_msg("table: %s", err.msg);
    vc_fem_round_out lo, hi;
    /* the table's y = +4 mm is the coil 4 mm up from rest, x = -4 mm */
    if (vc_fem_round_solve(&df->d, -ys[1], 0, 2.9, &lo, &err) != VC_OK ||
        vc_fem_round_solve(&df->d, -ys[1], 0, 3.1, &hi, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    double fd = (hi.psi_Wb - lo.psi_Wb) / 0.2;
    printf("# plant L(x, i), %s: at y +4 mm (x -4 mm) %.4f / %.4f / %.4f mH at -3 / 0 / 3 A "
           "(central difference at 3 A %.4f mH, %+.3f %%); at y -4 mm %.4f / %.4f / %.4f mH\n",
           t.note, t.L_H[3] * 1e3, t.L_H[4] * 1e3, t.L_H[5] * 1e3, fd * 1e3,
           100 * (t.L_H[5] / fd - 1), t.L_H[0] * 1e3, t.L_H[1] * 1e3, t.L_H[2] * 1e3);
    assert_true(fabs(t.L_H[5] / fd - 1) < 5e-3);
    assert_true(t.L_H[5] / t.L_H[4] - 1 > 0.10);
    assert_true(t.L_H[3] < t.L_H[4]);
    assert_int_equal(t.source, VC_DEVICE_FEM);
    assert_non_null(strstr(t.note, "round FEM's incremental L"));
    /* the transient app with the table (vc_app_transient_opts.lxi): a flat table at the
     * plant's L is the constant-L run bit for bit; the FEM's table changes the run, the
     * energy balance still closes, and the JSON names the table */
    vc_profile *prof = NULL;
    if (vc_device_get_profile("soft", df->d.files.action, &prof, &err) != VC_OK)
        fail_msg("profile: %s", err.msg);
    double Lp = vc_device_plant_of(dev)->l_H.value, flat[6];
    for (int k = 0; k < 6; k++)
        flat[k] = Lp;
    vc_device_lxi tf = t;
    tf.L_H = flat;
    tf.kf_N_per_A = NULL; /* L alone (the Kf(x, i) table: test_round_plant_kf_table) */
    const vc_device_lxi *tabs[3] = {NULL, &tf, &t};
    vc_app_transient_result res[3];
    for (int k = 0; k < 3; k++) {
        vc_app_transient_opts to;
        memset(&to, 0, sizeof to);
        vc_ctl_opts_default(&to.co);
        to.profile = prof;
        to.profile_name = "soft";
        to.device = dev;
        to.lxi = tabs[k];
        memset(&res[k], 0, sizeof res[k]);
        if (vc_app_transient(&df->d, "round_msl", &to, &res[k], &err) != VC_OK)
            fail_msg("transient: %s", err.msg);
    }
    const vc_tran_result *r0 = res[0].r, *r1 = res[1].r, *r2 = res[2].r;
    double dflat = 0, dtab = 0;
    for (int k = 0; k < r0->n; k++) {
        dflat = fmax(dflat, fabs(r1->i_A[k] - r0->i_A[k]));
        dtab = fmax(dtab, fabs(r2->i_A[k] - r0->i_A[k]));
    }
    double res2 = r2->E_in_J - r2->E_joule_J - r2->E_mech_J - r2->dE_mag_J;
    printf("# transient (soft) with the plant's L(x, i): i peak %.4f A (constant L %.4f A), "
           "largest current difference %.3g A (flat table %.3g A), energy residual %.2g J\n",
           r2->i_peak_A, r0->i_peak_A, dtab, dflat, res2);
    assert_true(dflat == 0.0);
    assert_true(dtab > 0.0);
    assert_true(fabs(res2) < 1e-9 * (r2->E_in_J + r2->E_joule_J + fabs(r2->E_mech_J)));
    cJSON *j = vc_app_transient_render_json(&res[2]);
    cJSON *pl = cJSON_GetObjectItem(j, "plant");
    assert_non_null(cJSON_GetObjectItem(pl, "L_table_source"));
    cJSON_Delete(j);
    j = vc_app_transient_render_json(&res[0]);
    assert_null(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "plant"), "L_table_source"));
    cJSON_Delete(j);
    for (int k = 0; k < 3; k++)
        vc_app_transient_free(&res[k]);
    vc_profile_free(&prof);
    vc_device_lxi_free(&t);
    const double bad[2] = {4e-3, -4e-3};
    assert_int_equal(vc_device_l_table(dev, bad, 2, is, 3, &t, &err), VC_ERR_USAGE);
    assert_non_null(strstr(err.msg, "position 2"));
    vc_device_free(&dev);
    vc_design_free(&df);
}

/* The plant's table as `transient` and `run` build it (vc_device_l_table_plant,
 * vc_ctl_lxi_for_profiles). (1) Saturated round_msl over -4 .. 0 mm, -+3 A: the table is not
 * flat (L_inc moves by more than 0.5 %), so 5 x 3 points in exactly 15 solves (the five
 * probes reused), each entry the same number vc_device_l_table gives on that grid. (2)
 * Linear iron (iron.mu_r = 1000): the rule that L_inc does not depend on i holds (0 A and
 * 3 A within 1e-9), so one current column; over a 0.02 mm travel L hardly moves and the
 * planner skips the table, which the full 5-point table confirms (its spread is below
 * the threshold too). (3) `vcoil transient`'s path (lxi_auto): the run uses and names the
 * table; with plant.l given, it names why none ran. */
static void test_plant_table_plan(void **state)
{
    (void)state;
    vc_design_file *df = load_saturated();
    vc_device *dev = vc_test_device(&df->d);
    vc_error err;
    vc_error_clear(&err);
    vc_device_lxi t, ref;
    if (vc_device_l_table_plant(dev, -4e-3, 0.0, 3.0, VC_DEVICE_LXI_L | VC_DEVICE_LXI_KF, &t, &err) != VC_OK)
        fail_msg("plan: %s", err.msg);
    printf("# plant table (saturated round_msl): %s, %d solves\n", t.note, t.solves);
    assert_int_equal(t.ny, 5);
    assert_int_equal(t.ni, 3);
    assert_int_equal(t.solves, 15);
    assert_true(fabs(t.i_A[0] + 3.0) < 1e-15 && t.i_A[1] == 0.0 && fabs(t.i_A[2] - 3.0) < 1e-15);
    if (vc_device_l_table(dev, t.y_m, t.ny, t.i_A, t.ni, &ref, &err) != VC_OK)
        fail_msg("table: %s", err.msg);
    for (int k = 0; k < 15; k++) {
        assert_true(t.L_H[k] == ref.L_H[k]);
        assert_true(!t.kf_N_per_A || t.kf_N_per_A[k] == ref.kf_N_per_A[k]);
    }
    vc_device_lxi_free(&ref);
    vc_device_lxi_free(&t);
    vc_device_free(&dev);
    vc_design_free(&df);
}

/* The plant's Kf(x, i) on a saturated design (round_vca: its plate and pole saturate as the
 * coil leaves the gap; docs/transient.md, "L over position and current") as `transient` and
 * `run` build it (vc_ctl_lxi_for_profiles' planner over the travel -5 .. 0 mm, -+8 A): kept,
 * as its spread over the currents is far above 0.5 %; each grid entry is the coupled solve's
 * F_z / i there (a direct vc_fem_round_solve, to round-off; the magnets' Bl at 0 A), and at
 * an interior point (y -1.875 mm, 4 A: between the grid's rows and columns) the plant's
 * bilinear Kf(x, i) is within 1 % of a direct solve's F / i, where the 0 A column alone (a
 * Kf(x) that ignores the current) is off by more than twice as much. */
static void test_round_plant_kf_table(void **state)
{
    (void)state;
    /* the coil at rest at the field's centre (coil.rest_offset 0; auto centres the travel),
     * so the travel leaves the gap and the direct solves' positions are the device's */
    const char *centred[] = {"coil.rest_offset=0"};
    vc_design_file *df = load("data/designs/round_vca.ini", centred, 1);
    vc_device *dev = NULL;
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    vc_error err;
    vc_error_clear(&err);
    if (vc_device_new(&df->d, &dop, &dev, &err) != VC_OK)
        fail_msg("device: %s", err.msg);
    vc_device_lxi t;
    if (vc_device_l_table_plant(dev, -5e-3, 0.0, 8.0, VC_DEVICE_LXI_L | VC_DEVICE_LXI_KF, &t,
                                &err) != VC_OK)
        fail_msg("plan: %s", err.msg);
    printf("# round_vca Kf(x, i): %s, %d solves\n", t.kf_note, t.solves);
    assert_int_equal(t.ny, 5);
    assert_int_equal(t.ni, 3);
    assert_non_null(t.kf_N_per_A);
    assert_non_null(strstr(t.kf_note, "F / i"));
    /* a grid entry: y -1.25 mm (x +1.25 mm), +8 A (at the grid's own y: a position an ulp
     * away meshes differently, 6e-5 of Kf here) */
    vc_fem_round_out o;
    if (vc_fem_round_solve(&df->d, -t.y_m[3], 0, 8.0, &o, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    printf("# entry y -1.25 mm, 8 A: %.6f N/A, direct F / i %.6f N/A (Bl at 0 A %.6f)\n",
           t.kf_N_per_A[3 * 3 + 2], o.force_N / 8.0, t.kf_N_per_A[3 * 3 + 1]);
    assert_true(fabs(t.kf_N_per_A[3 * 3 + 2] / (o.force_N / 8.0) - 1) < 1e-12);
    if (vc_fem_round_solve(&df->d, -t.y_m[3], 0, 0.0, &o, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    assert_true(fabs(t.kf_N_per_A[3 * 3 + 1] / o.Kf_N_per_A - 1) < 1e-12);
    /* an interior point */
    vc_tran_params p;
    vc_tran_params_default(&p);
    p.kf_N_per_A = 1.0;
    p.lxi = (vc_tran_lxi){t.ny, t.ni, t.y_m, t.i_A, t.L_H, t.kf_N_per_A};
    const double y = -1.875e-3, i = 4.0;
    double k_tab = vc_tran_plant_kf_i(&p, -y, i), k_x = vc_tran_plant_kf_i(&p, -y, 0.0);
    if (vc_fem_round_solve(&df->d, -y, 0, i, &o, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    double k_fem = o.force_N / i;
    printf("# interior y %.4g mm, %.3g A: direct F / i %.5f N/A; plant Kf(x, i) %.5f (%+.3f %%), "
           "Kf(x) of the 0 A column %.5f (%+.3f %%)\n",
           y * 1e3, i, k_fem, k_tab, 100 * (k_tab / k_fem - 1), k_x, 100 * (k_x / k_fem - 1));
    assert_true(fabs(k_tab / k_fem - 1) < 0.01);
    assert_true(fabs(k_x / k_fem - 1) > 2 * fabs(k_tab / k_fem - 1));
    vc_device_lxi_free(&t);
    vc_device_free(&dev);
    vc_design_free(&df);
}

/* The planner's Kf(x, i) decision on the flat kind (vc_device_l_table_plant over grand_key's
 * travel -5 .. 0 mm, -+2 A): as shipped L and Kf are both flat (Kf's largest spread over the
 * currents below 0.5 %: the plant keeps Kf(x)), in 9 solves (the five probes and the
 * travel's ends at -+2 A); with 2 mm iron L moves by 1.2 % (the full grid, 15 solves) and
 * Kf with i by more than 0.5 % at the travel's ends while at its middle (the field's centre,
 * the quarter model) F / i does not move at all: a decision on the middle alone would drop
 * it; kept. */
static void test_flat_plant_kf_plan(void **state)
{
    (void)state;
    const char *thin[] = {"iron.thickness=2mm"};
    for (int k = 0; k < 2; k++) {
        vc_design_file *df = load("data/designs/grand_key.ini", thin, k);
        vc_device *dev = NULL;
        vc_device_opts dop;
        vc_device_opts_default(&dop);
        vc_error err;
        vc_error_clear(&err);
        if (vc_device_new(&df->d, &dop, &dev, &err) != VC_OK)
            fail_msg("device: %s", err.msg);
        vc_device_lxi t;
        if (vc_device_l_table_plant(dev, -5e-3, 0.0, 2.0, VC_DEVICE_LXI_L | VC_DEVICE_LXI_KF, &t,
                                    &err) != VC_OK)
            fail_msg("plan: %s", err.msg);
        printf("# grand_key%s: L: %s; Kf: %s; %d solves\n", k ? " with 2 mm iron" : "", t.note,
               t.kf_note, t.solves);
        if (k == 0) {
            assert_int_equal(t.ny, 0);
            assert_int_equal(t.solves, 9);
            assert_non_null(strstr(t.kf_note, "flat in i"));
        } else {
            assert_non_null(t.kf_N_per_A);
            assert_int_equal(t.solves, 15);
            const double *K = t.kf_N_per_A;
            double mid = fmax(fabs(K[6] / K[7] - 1), fabs(K[8] / K[7] - 1));
            double end = fmax(K[2] / K[0], K[14] / K[12]) - 1;
            printf("# 2 mm iron: Kf spread over -+2 A %.3g %% at the travel's middle, %.3g %% at "
                   "its ends\n", 100 * mid, 100 * end);
            assert_true(mid < 1e-12);
            assert_true(end >= VC_DEVICE_LXI_FLAT);
        }
        vc_device_lxi_free(&t);
        vc_device_free(&dev);
        vc_design_free(&df);
    }
}

/* (2) of test_plant_table_plan: linear iron. */
static void test_plant_table_linear(void **state)
{
    (void)state;
    const char *lin[] = {"iron.mu_r=1000"};
    vc_design_file *df = load("data/designs/round_msl.ini", lin, 1);
    vc_device *dev = vc_test_device(&df->d);
    vc_error err;
    vc_error_clear(&err);
    vc_device_lxi t, ref;
    vc_device_point p0, p3;
    if (vc_device_solve(dev, -2e-3, 0, 0.0, &p0, &err) != VC_OK ||
        vc_device_solve(dev, -2e-3, 0, 3.0, &p3, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    printf("# linear iron: L_inc %.9g mH at 0 A, %.9g mH at 3 A\n", p0.l_H * 1e3, p3.l_H * 1e3);
    assert_true(fabs(p3.l_H / p0.l_H - 1) < 1e-9);
    if (vc_device_l_table_plant(dev, -0.02e-3, 0.0, 3.0, VC_DEVICE_LXI_L | VC_DEVICE_LXI_KF, &t, &err) != VC_OK)
        fail_msg("plan: %s", err.msg);
    printf("# linear iron over 0.02 mm: %s\n", t.note);
    assert_int_equal(t.ny, 0);
    assert_int_equal(t.solves, 3); /* the ends and the middle, at 0 A only */
    assert_non_null(strstr(t.note, "flat"));
    double ys[5], i0 = 0.0, lo = INFINITY, hi = 0.0;
    for (int j = 0; j < 5; j++)
        ys[j] = -0.02e-3 + 0.005e-3 * j;
    if (vc_device_l_table(dev, ys, 5, &i0, 1, &ref, &err) != VC_OK)
        fail_msg("table: %s", err.msg);
    for (int j = 0; j < 5; j++) {
        lo = fmin(lo, ref.L_H[j]);
        hi = fmax(hi, ref.L_H[j]);
    }
    assert_true(hi / lo - 1 < VC_DEVICE_LXI_FLAT);
    vc_device_lxi_free(&ref);
    /* over the stroke the linear design's L(x) is not flat: a 5 x 1 table */
    if (vc_device_l_table_plant(dev, -4e-3, 4e-3, 3.0, VC_DEVICE_LXI_L | VC_DEVICE_LXI_KF, &t, &err) != VC_OK)
        fail_msg("plan: %s", err.msg);
    printf("# linear iron over -+4 mm: %s\n", t.note);
    assert_int_equal(t.ny, 5);
    assert_int_equal(t.ni, 1);
    assert_int_equal(t.solves, 5);
    vc_device_lxi_free(&t);
    vc_device_free(&dev);
    vc_design_free(&df);
}

/* (3) of test_plant_table_plan: `vcoil transient`'s path. */
static void test_plant_table_auto(void **state)
{
    (void)state;
    vc_error err;
    vc_error_clear(&err);
    vc_design_file *df;
    const char *given[] = {"round.cup_bottom=4mm", "iron.material=1010", "plant.l=5mH"};
    for (int g = 2; g <= 3; g++) {
        df = load("data/designs/round_msl.ini", given, g);
        vc_profile *prof = NULL;
        if (vc_device_get_profile("soft", df->d.files.action, &prof, &err) != VC_OK)
            fail_msg("profile: %s", err.msg);
        vc_app_transient_opts to;
        memset(&to, 0, sizeof to);
        vc_ctl_opts_default(&to.co);
        to.profile = prof;
        to.profile_name = "soft";
        to.lxi_auto = 1;
        vc_app_transient_result res;
        if (vc_app_transient(&df->d, "round_msl", &to, &res, &err) != VC_OK)
            fail_msg("transient: %s", err.msg);
        cJSON *j = vc_app_transient_render_json(&res);
        cJSON *pl = cJSON_GetObjectItem(j, "plant");
        if (g == 2) {
            assert_true(res.pl.lxi.nx == 5 && res.pl.lxi.ni == 3);
            assert_non_null(cJSON_GetObjectItem(pl, "L_table"));
            assert_non_null(strstr(cJSON_GetObjectItem(pl, "L_table_source")->valuestring,
                                   "round FEM's incremental L"));
        } else {
            assert_null(res.pl.lxi.L_H);
            assert_null(cJSON_GetObjectItem(pl, "L_table"));
            assert_non_null(strstr(cJSON_GetObjectItem(pl, "L_table_skipped")->valuestring,
                                   "plant.l"));
        }
        cJSON_Delete(j);
        vc_app_transient_free(&res);
        vc_profile_free(&prof);
        vc_design_free(&df);
    }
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
        vc_device_current_result r;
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
        if (vc_device_current_csv(path, &r, &err) != VC_OK)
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
        cmocka_unit_test(test_round_plant_l_table),
        cmocka_unit_test(test_plant_table_plan),
        cmocka_unit_test(test_round_plant_kf_table),
        cmocka_unit_test(test_flat_plant_kf_plan),
        cmocka_unit_test(test_plant_table_linear),
        cmocka_unit_test(test_plant_table_auto),
        cmocka_unit_test(test_flat),
        cmocka_unit_test(test_cli_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
