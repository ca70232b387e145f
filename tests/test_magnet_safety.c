/* test_magnet_safety.c - the magnets' temperature (Br and HcJ by their coefficients)
 * and the demagnetisation check of `fem` and `run` (docs/fem.md, "Magnets"). */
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
#include "core/fileio.h"
#include "fem/fem.h"
#include "testutil.h"
#include <cjson/cJSON.h>

static vc_design_file *load(const char *path, const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load(path, sets, n, &df, &err) != VC_OK)
        fail_msg("load %s: %s", path, err.msg);
    return df;
}

/* magnet.grade sets HcJ and both coefficients from the table; Br and HcJ at
 * magnet.temperature follow them linearly; with linear iron (iron.mu_r) the whole
 * field is linear in Br, so the gap field at 120 degC is (1 - 0.12 %/K x 100 K) =
 * 0.88 of the 20 degC one to the solver's tolerance, on both kinds. */
static void test_temperature(void **state)
{
    (void)state;
    const char *hot[] = {"magnet.temperature=120degC", "iron.mu_r=1000"};
    const char *cold[] = {"iron.mu_r=1000"};
    const char *designs[2] = {"data/designs/grand_key.ini", "data/designs/round_vca.ini"};
    for (int k = 0; k < 2; k++) {
        vc_design_file *h = load(designs[k], hot, 2), *c = load(designs[k], cold, 1);
        assert_true(fabs(c->d.magnet.hcj_A_per_m - 955e3) < 1e-6);
        assert_true(fabs(c->d.magnet.temp_coeff_br_per_K + 0.0012) < 1e-12);
        assert_true(fabs(vc_design_magnet_br(&h->d) / vc_design_magnet_br(&c->d) - 0.88) < 1e-12);
        assert_true(fabs(vc_design_magnet_hcj(&h->d) / vc_design_magnet_hcj(&c->d) - 0.4) < 1e-12);
        vc_app_fem_opts o;
        vc_app_fem_opts_default(&o);
        vc_error err;
        vc_error_clear(&err);
        double B[2];
        for (int j = 0; j < 2; j++) {
            const vc_design *d = j ? &h->d : &c->d;
            if (k == 0) {
                vc_app_fem_result r;
                if (vc_app_fem(d, &o, &r, &err) != VC_OK)
                    fail_msg("fem: %s", err.msg);
                B[j] = r.out.B_gap_mean_T;
            } else {
                vc_app_round_result r;
                if (vc_app_round_fem(d, &o, &r, &err) != VC_OK)
                    fail_msg("round fem: %s", err.msg);
                B[j] = r.out.B_gap_mean_T;
            }
        }
        printf("# %s, mu_r 1000: gap field %.6f T at 20 degC, %.6f T at 120 degC (ratio %.8f)\n",
               designs[k], B[0], B[1], B[1] / B[0]);
        assert_true(fabs(B[1] / B[0] - 0.88) < 1e-7);
        vc_design_free(&h);
        vc_design_free(&c);
    }
}

/* The check itself: grand_key as shipped (N42 at 20 degC) passes at its drive's
 * largest current with a margin above 30 %, the worst element inside a magnet
 * (2.05 .. 7 mm from the centre, above the magnet gap's 1.5 mm); round_vca with
 * an N35 disc at 120 degC (HcJ 955 -> 382 kA/m) passes without current and fails
 * with a 3x pulse of its soft profile's peak (3 x 3.54 A), the worst element on
 * the disc's rim side, below the pole (z < 0). A weaker knee must fail where a
 * stronger passes: the margin is 1 - H / HcJ, tested against the figures. The
 * reverse field away from corners converges under refinement (at 6 A: 481.8,
 * 512.9, 508.4, 508.5 kA/m at size_scale 1, 0.6, 0.4, 0.3; the default mesh is 5 %
 * low) where the element peak at the rim's corner grows (1018 to 1556 kA/m):
 * 0.6 against 0.4 within 2 %, the peak growing. */
static void test_demag_check(void **state)
{
    (void)state;
    vc_design_file *gk = load("data/designs/grand_key.ini", NULL, 0);
    vc_device_demag r;
    vc_error err;
    vc_error_clear(&err);
    double i2 = gk->d.drive.current_max_A;
    const char *nm[1] = {"drive.current_max"};
    if (vc_device_demag_check(&gk->d, 1, &i2, nm, &r, &err) != VC_OK)
        fail_msg("check: %s", err.msg);
    vc_app_demag_render_text(stdout, &r);
    assert_true(r.pass && r.row[0].margin > 0.3 && r.row[0].margin < 0.9);
    assert_true(fabs(r.row[0].margin - (1 - r.row[0].H_reverse_A_per_m / 955e3)) < 1e-12);
    assert_true(fabs(r.row[0].xy_m[0]) > 2.05e-3 && fabs(r.row[0].xy_m[0]) < 7e-3);
    assert_true(fabs(r.row[0].xy_m[1]) > 1.5e-3);
    vc_design_free(&gk);

    const char *n35[] = {"magnet.grade=", "magnet.br=1.19T", "magnet.grade=N35",
                         "magnet.temperature=120degC"};
    vc_design_file *rv = load("data/designs/round_vca.ini", n35, 4);
    double ip[2] = {0.0, 3 * 3.542};
    const char *names[2] = {"no current", "3x soft peak"};
    if (vc_device_demag_check(&rv->d, 2, ip, names, &r, &err) != VC_OK)
        fail_msg("check: %s", err.msg);
    vc_app_demag_render_text(stdout, &r);
    assert_true(fabs(r.hcj_A_per_m - 382e3) < 1e-6);
    assert_true(r.row[0].margin > 0.0 && r.row[1].margin < -0.1 && !r.pass && r.worst == 1);
    assert_true(r.row[1].xy_m[1] < 0.0);
    cJSON *j = vc_app_demag_render_json(&r);
    assert_false(cJSON_IsTrue(cJSON_GetObjectItem(j, "pass")));
    assert_true(fabs(vc_test_json_num(j, "margin") - r.row[1].margin) < 1e-12);
    cJSON_Delete(j);

    /* mesh convergence of the figure the check uses */
    vc_fem_round_out a, b;
    const char *mid[] = {"magnet.grade=", "magnet.br=1.19T", "magnet.grade=N35",
                         "magnet.temperature=120degC", "fem.size_scale=0.6"};
    vc_design_file *rm = load("data/designs/round_vca.ini", mid, 5);
    const char *fine[] = {"magnet.grade=", "magnet.br=1.19T", "magnet.grade=N35",
                          "magnet.temperature=120degC", "fem.size_scale=0.4"};
    vc_design_file *rf = load("data/designs/round_vca.ini", fine, 5);
    if (vc_fem_round_solve(&rm->d, 0.0, 0, 6.0, &a, &err) != VC_OK ||
        vc_fem_round_solve(&rf->d, 0.0, 0, 6.0, &b, &err) != VC_OK)
        fail_msg("solve: %s", err.msg);
    printf("# reverse field away from corners %.1f / %.1f kA/m (%d / %d triangles), element peak "
           "%.1f / %.1f kA/m\n",
           a.H_magnet_far_reverse_A_per_m * 1e-3, b.H_magnet_far_reverse_A_per_m * 1e-3,
           a.triangles, b.triangles, a.H_magnet_reverse_A_per_m * 1e-3,
           b.H_magnet_reverse_A_per_m * 1e-3);
    assert_true(fabs(b.H_magnet_far_reverse_A_per_m / a.H_magnet_far_reverse_A_per_m - 1) < 0.02);
    assert_true(b.H_magnet_reverse_A_per_m > a.H_magnet_reverse_A_per_m);
    vc_design_free(&rv);
    vc_design_free(&rm);
    vc_design_free(&rf);
}

/* The check along the stroke (vc_device_demag_check_stroke): round_vca with an N35 disc at
 * 120 degC at its soft profile's peak (3.542 A), the coil at -s, 0, +s (round.stroke):
 * the row's field is the largest of the six solves (each position, both signs), taken
 * independently here to 1e-9, at the position it names; its margin is at most the
 * at-rest one (the rest is among the positions), and the JSON gives the position. */
static void test_demag_stroke(void **state)
{
    (void)state;
    /* rest at the field's centre (coil.rest_offset 0), so that the device's positions from
     * rest are the engine's, -s .. s within the cup */
    const char *n35[] = {"magnet.grade=", "magnet.br=1.19T", "magnet.grade=N35",
                         "magnet.temperature=120degC", "coil.rest_offset=0"};
    vc_design_file *rv = load("data/designs/round_vca.ini", n35, 5);
    double s = rv->d.round.stroke_m, pos[3] = {-s, 0.0, s}, ip = 3.542;
    const char *names[1] = {"soft peak"};
    vc_device_demag r, r0;
    vc_error err;
    vc_error_clear(&err);
    if (vc_device_demag_check_stroke(&rv->d, 1, &ip, names, 3, pos, &r, &err) != VC_OK ||
        vc_device_demag_check(&rv->d, 1, &ip, names, &r0, &err) != VC_OK)
        fail_msg("check: %s", err.msg);
    vc_app_demag_render_text(stdout, &r);
    double worst = -INFINITY, xw = NAN;
    for (int q = 0; q < 3; q++)
        for (int sg = -1; sg <= 1; sg += 2) {
            vc_fem_round_out o;
            if (vc_fem_round_solve(&rv->d, pos[q], 0, sg * ip, &o, &err) != VC_OK)
                fail_msg("solve: %s", err.msg);
            if (o.H_magnet_far_reverse_A_per_m > worst) {
                worst = o.H_magnet_far_reverse_A_per_m;
                xw = pos[q];
            }
        }
    printf("# along the stroke (%g mm): worst %.1f kA/m with the coil at %+.2f mm, margin %+.1f %% "
           "(at rest %+.1f %%)\n",
           s * 1e3, worst * 1e-3, xw * 1e3, 100 * r.row[0].margin, 100 * r0.row[0].margin);
    assert_true(fabs(r.row[0].H_reverse_A_per_m / worst - 1) < 1e-9);
    assert_true(r.row[0].x_m == xw);
    assert_true(r.row[0].margin <= r0.row[0].margin);
    assert_int_equal(r.n_pos, 3);
    cJSON *j = vc_app_demag_render_json(&r);
    cJSON *p0 = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "profiles"), 0);
    assert_true(fabs(vc_test_json_num(p0, "position_m") - xw) < 1e-15);
    cJSON_Delete(j);
    assert_int_equal(vc_device_demag_check_stroke(&rv->d, 1, &ip, names, 0, pos, &r, &err),
                     VC_ERR_USAGE);
    vc_design_free(&rv);
}

/* `vcoil run` exits 4 on a magnet that would demagnetise (round_vca with an N35
 * disc at 120 degC, its double-blow peak of 6 A), naming the position and the
 * margin in failed_checks; with thermal.magnet_coupling the magnets are hotter by the
 * coupling times the transients' worst steady coil rise; `vcoil fem --json` gives the
 * margin. */
static void test_run_exit(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_demagXXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[800], *out = NULL, *err = NULL;
    snprintf(args, sizeof args,
             "run data/designs/round_vca.ini --set magnet.grade= --set magnet.br=1.19T "
             "--set magnet.grade=N35 "
             "--set magnet.temperature=120degC --set thermal.magnet_coupling=0.5 -o %s/out",
             dir);
    int rc = vc_test_vcoil_run(args, &out, &err);
    char *line = err ? strstr(err, "demagnetisation check") : NULL;
    printf("# run: exit %d; %.400s\n", rc, line ? line : "(no check line)");
    assert_int_equal(rc, 4);
    assert_non_null(line);
    assert_non_null(strstr(line, "FAIL (the magnet would demagnetise)"));
    free(out);
    free(err);
    snprintf(args, sizeof args, "%s/out/results.json", dir);
    char *text = NULL;
    vc_error e;
    assert_int_equal(vc_file_read_all(args, &text, NULL, &e), VC_OK);
    cJSON *root = cJSON_Parse(text);
    const cJSON *fc = cJSON_GetObjectItem(root, "failed_checks");
    assert_true(cJSON_IsString(fc) && strstr(fc->valuestring, "demagnetisation: double-blow"));
    const cJSON *dm = cJSON_GetObjectItem(root, "demag");
    assert_true(vc_test_json_num(dm, "margin") < 0);
    /* the magnets at 120 degC + 0.5 x the worst steady coil rise of the run's transients,
     * checked along the profiles' travel (its ends and rest) */
    double rise = 0.0;
    const cJSON *tj;
    cJSON_ArrayForEach(tj, cJSON_GetObjectItem(root, "transient"))
        rise = fmax(rise, vc_test_json_num(tj, "T_rise_steady_K"));
    printf("# run with thermal.magnet_coupling 0.5: coil rise %.3f K, magnets at %.3f degC\n",
           rise, vc_test_json_num(dm, "magnet_temperature_K") - 273.15);
    assert_true(rise > 1.0);
    assert_true(fabs(vc_test_json_num(dm, "magnet_temperature_K") - (393.15 + 0.5 * rise)) < 1e-9);
    assert_true(fabs(vc_test_json_num(dm, "coil_rise_K") - rise) < 1e-12);
    assert_int_equal((int)vc_test_json_num(dm, "positions"), 3);
    cJSON_Delete(root);
    free(text);
    vc_test_rmtree(dir);
    assert_int_equal(vc_test_vcoil_run("fem data/designs/grand_key.ini --json", &out, &err), 0);
    root = cJSON_Parse(out);
    double m = vc_test_json_num(root, "demag_margin");
    printf("# grand_key fem --json: demag_margin %.4f\n", m);
    assert_true(m > 0.3 && m < 0.9);
    cJSON_Delete(root);
    free(out);
    free(err);
}

/* thermal.magnet_coupling: the magnets take the fraction k of the coil's steady rise
 * (the thermal model's P R_th over the soft profile, with a warm thermal.r_th of 150 K/W
 * so the rise is tens of kelvin). With linear iron the field is linear in Br, so the
 * hotter magnet's Kf (at the profile's peak, at rest) falls by the grade's temperature
 * coefficient times the magnets' rise, (1 + a_Br k dT), and HcJ by
 * (1 + a_HcJ k dT), both read from the loaded grade; the margin falls with HcJ, and the
 * rendered JSON gives the coupling and the rise. */
static void test_magnet_coupling(void **state)
{
    (void)state;
    const char *sets[] = {"iron.mu_r=1000", "thermal.r_th=150K/W", "thermal.magnet_coupling=0.6"};
    vc_design_file *df = load("data/designs/grand_key.ini", sets, 3);
    const vc_design *d = &df->d;
    vc_error err;
    vc_error_clear(&err);
    vc_profile *prof = NULL;
    if (vc_device_get_profile("soft", d->files.action, &prof, &err) != VC_OK)
        fail_msg("profile: %s", err.msg);
    vc_app_transient_opts to;
    memset(&to, 0, sizeof to);
    vc_ctl_opts_default(&to.co);
    to.profile = prof;
    to.profile_name = "soft";
    vc_app_transient_result tr;
    if (vc_app_transient(d, "grand_key", &to, &tr, &err) != VC_OK)
        fail_msg("transient: %s", err.msg);
    double rise = tr.r->T_rise_steady_K, ip = tr.r->i_peak_A;
    vc_app_transient_free(&tr);
    vc_profile_free(&prof);
    double T0 = d->magnet.temperature_K, Th = vc_design_magnet_temperature(d, rise);
    vc_design dh = *d;
    dh.magnet.temperature_K = Th;
    const char *nm[1] = {"soft"};
    vc_device_demag c, h;
    if (vc_device_demag_check(d, 1, &ip, nm, &c, &err) != VC_OK ||
        vc_device_demag_check(&dh, 1, &ip, nm, &h, &err) != VC_OK)
        fail_msg("demag: %s", err.msg);
    double dT = Th - T0, a = d->magnet.temp_coeff_br_per_K, b = d->magnet.temp_coeff_hcj_per_K;
    double kc = c.row[0].kf_N_per_A, kh = h.row[0].kf_N_per_A;
    printf("# coupling 0.6, coil rise %.3f K: magnets %.2f -> %.2f degC; Br %.5f -> %.5f T, "
           "Kf %.5f -> %.5f N/A (ratio %.8f, want %.8f), HcJ %.1f -> %.1f kA/m, margin %+.2f -> "
           "%+.2f %%\n",
           rise, T0 - 273.15, Th - 273.15, c.br_T, h.br_T, kc, kh, kh / kc, 1 + a * dT,
           c.hcj_A_per_m * 1e-3, h.hcj_A_per_m * 1e-3, 100 * c.row[0].margin,
           100 * h.row[0].margin);
    assert_true(rise > 10.0);
    assert_true(fabs(dT - 0.6 * rise) < 1e-9);
    assert_true(fabs(h.br_T / c.br_T - (1 + a * dT)) < 1e-12);
    /* 2e-5: the coil's own field does not scale with Br, and its self-force on a mesh that
     * is not exactly symmetric is 5e-6 of Kf; the effect tested is 1.7e-2 */
    assert_true(fabs(kh / kc - (1 + a * dT)) < 2e-5);
    assert_true(fabs(h.hcj_A_per_m / c.hcj_A_per_m - (1 + b * dT)) < 1e-12);
    assert_true(fabs(h.row[0].margin - (1 - h.row[0].H_reverse_A_per_m / h.hcj_A_per_m)) < 1e-12);
    assert_true(h.row[0].margin < c.row[0].margin - 0.01);
    h.magnet_T_given_K = T0;
    h.coupling = 0.6;
    h.coil_rise_K = rise;
    cJSON *j = vc_app_demag_render_json(&h);
    assert_true(fabs(vc_test_json_num(j, "coil_rise_K") - rise) < 1e-12);
    assert_true(fabs(vc_test_json_num(j, "magnet_temperature_K") - Th) < 1e-12);
    cJSON_Delete(j);
    /* none (the default) keeps magnet.temperature whatever the rise */
    df->d.thermal.magnet_coupling = 0.0;
    assert_true(vc_design_magnet_temperature(&df->d, rise) == T0);
    vc_design_free(&df);
}

/* thermal.magnet_coupling feeds the plant (vc_ctl_magnet_kf_factor, docs/transient.md):
 * grand_key with linear iron (mu_r 1000: the field scales with Br), r_th 150 K/W, k 0.6.
 * The transient runs once at magnet.temperature, then with the magnets at T_m =
 * magnet.temperature + k x that run's steady coil rise: every Kf of the plant times the
 * FEM's Kf(T_m) / Kf at rest, which equals the grade's Br coefficient 1 + a_Br (T_m - T0)
 * within 2e-5 (test_magnet_coupling's bound: the coil's own field does not scale with Br);
 * the force the plant delivers falls by that factor against the run without coupling at
 * the same current (the controller keeps its Kf, so the current hardly moves), and the
 * JSON names the temperature and the factor. */
static void test_magnet_coupling_plant(void **state)
{
    (void)state;
    const char *sets[] = {"iron.mu_r=1000", "thermal.r_th=150K/W", "thermal.magnet_coupling=0.6"};
    vc_app_transient_result tr[2];
    vc_design_file *df[2];
    vc_error err;
    vc_error_clear(&err);
    vc_profile *prof = NULL;
    for (int k = 0; k < 2; k++) {
        df[k] = load("data/designs/grand_key.ini", sets, k ? 3 : 2);
        if (!prof && vc_device_get_profile("soft", df[k]->d.files.action, &prof, &err) != VC_OK)
            fail_msg("profile: %s", err.msg);
        vc_app_transient_opts to;
        memset(&to, 0, sizeof to);
        vc_ctl_opts_default(&to.co);
        to.profile = prof;
        to.profile_name = "soft";
        if (vc_app_transient(&df[k]->d, "grand_key", &to, &tr[k], &err) != VC_OK)
            fail_msg("transient: %s", err.msg);
    }
    const vc_design *d = &df[1]->d;
    double T0 = d->magnet.temperature_K, dT = tr[1].magnet_T_K - T0;
    double f = tr[1].kf_magnet_factor, want = 1 + d->magnet.temp_coeff_br_per_K * dT;
    double kc = vc_tran_plant_kf(&tr[0].pl, 0.0), kh = vc_tran_plant_kf(&tr[1].pl, 0.0);
    int n = tr[0].r->n - 1, km = 0;
    for (int k = 0; k <= n; k++) /* the sample of the largest force */
        if (fabs(tr[1].r->F_del_N[k]) > fabs(tr[1].r->F_del_N[km]))
            km = k;
    double Fc = tr[0].r->F_del_N[km] / tr[0].r->i_A[km], Fh = tr[1].r->F_del_N[km] / tr[1].r->i_A[km];
    printf("# plant with thermal.magnet_coupling 0.6: first run's coil rise %.3f K, magnets %.2f degC; "
           "Kf %.5f -> %.5f N/A, factor %.8f (coefficient %.8f); F / i at the peak %.5f -> %.5f "
           "N/A; first run's rise %.3f K, the hot run's %.3f K\n",
           tr[1].magnet_rise_K, tr[1].magnet_T_K - 273.15, kc, kh, f, want, Fc, Fh,
           tr[1].magnet_rise_K, tr[1].r->T_rise_steady_K);
    assert_true(tr[0].kf_magnet_factor == 1.0);
    assert_true(tr[1].magnet_rise_K > 10.0);
    assert_true(fabs(dT - 0.6 * tr[1].magnet_rise_K) < 1e-9);
    assert_true(fabs(f - want) < 2e-5);
    assert_true(f < 0.99);
    assert_true(fabs(kh / kc - f) < 1e-12);
    assert_true(fabs(Fh / Fc - f) < 1e-12);
    cJSON *j = vc_app_transient_render_json(&tr[1]);
    cJSON *pl = cJSON_GetObjectItem(j, "plant");
    assert_true(fabs(cJSON_GetObjectItem(pl, "Kf_magnet_factor")->valuedouble - f) < 1e-15);
    assert_true(fabs(cJSON_GetObjectItem(pl, "magnet_temperature_K")->valuedouble -
                     tr[1].magnet_T_K) < 1e-12);
    cJSON_Delete(j);
    j = vc_app_transient_render_json(&tr[0]);
    assert_null(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "plant"), "Kf_magnet_factor"));
    cJSON_Delete(j);
    for (int k = 0; k < 2; k++) {
        vc_app_transient_free(&tr[k]);
        vc_design_free(&df[k]);
    }
    vc_profile_free(&prof);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_temperature),
        cmocka_unit_test(test_demag_check),
        cmocka_unit_test(test_demag_stroke),
        cmocka_unit_test(test_run_exit),
        cmocka_unit_test(test_magnet_coupling),
        cmocka_unit_test(test_magnet_coupling_plant),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
