/* test_transient_cli.c - `vcoil transient` end to end on the default design and the
 * shipped profiles: the JSON keys (docs/architecture.md), their consistency with the time series it writes
 * (two ways of the same figure), the figures, a failed check exits 4 naming it, and the
 * turns sweep agrees with single runs and with the drive's limits. */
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
#include "core/fileio.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

static char dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/vctest_tran_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return vc_test_rmtree(dir);
}

static int is_png(const char *path)
{
    unsigned char m[8] = {0};
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    size_t got = fread(m, 1, 8, fp);
    fclose(fp);
    return got == 8 && m[0] == 0x89 && m[1] == 'P' && m[2] == 'N' && m[3] == 'G';
}

/* The soft profile: every JSON key of docs/architecture.md; the RMS force error and the peaks against the CSV
 * series (same numbers, computed again here); j_peak = N i_peak / (h_b l_b) with the
 * design's 218 turns over 19.8 mm x 2.1 mm; j_rms from the exact integral of i^2 against
 * the trapezoid over the samples (1 %: 0.1 ms samples of a current with 1 ms steps);
 * P_j mean x duration = E_j; the energy balance closes; eq. 8 between the F_mod and
 * F_target columns and the profile file; the three figures exist. */
static void test_transient_soft(void **state)
{
    (void)state;
    char args[1024], csv[512], *out = NULL, *err = NULL;
    snprintf(csv, sizeof csv, "%s/soft.csv", dir);
    snprintf(args, sizeof args,
             "transient " DESIGN " --profile data/profiles/soft.csv --json --csv '%s' --plot '%s/soft'",
             csv, dir);
    int rc = vc_test_vcoil_run(args, &out, &err);
    if (rc != 0)
        print_message("%s\n", err);
    assert_int_equal(rc, 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    const char *keys[] = {"V_peak_V", "i_peak_A", "j_peak_A_per_mm2", "j_rms_A_per_mm2",
                          "P_j_mean_W", "T_rise_K", "force_rms_error_N", "force_peak_error_N"};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        assert_true(vc_test_json_num(j, keys[k]) >= 0);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(j, "pass")));
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(j, "failed_checks")), 0);
    /* the loop's computation time is reported (its value is this machine's, not tested) */
    assert_true(cJSON_IsNumber(cJSON_GetObjectItem(j, "update_time_worst_s")));
    /* the human summary names the figures on stderr in --json mode */
    assert_non_null(strstr(err, "checks      pass"));

    double i_peak = vc_test_json_num(j, "i_peak_A"), jp = vc_test_json_num(j, "j_peak_A_per_mm2");
    assert_true(fabs(jp - 218 * i_peak / (19.8 * 2.1)) < 1e-9 * jp);
    assert_true(fabs(vc_test_json_num(j, "P_j_mean_W") * vc_test_json_num(j, "duration_s") - vc_test_json_num(j, "E_j_J")) <
                1e-12 * vc_test_json_num(j, "E_j_J"));
    assert_true(fabs(vc_test_json_num(j, "energy_residual_J")) < 1e-12 * vc_test_json_num(j, "energy_in_J"));
    assert_true(vc_test_json_num(j, "V_peak_V") <= 15.0 && i_peak <= 2.0);

    vc_csv *c = NULL;
    vc_error e;
    assert_int_equal(vc_csv_read(csv, &c, &e), VC_OK);
    int ci = vc_csv_col(c, "i_A"), cerr = vc_csv_col(c, "F_error_N"), ct = vc_csv_col(c, "t_s");
    int cm = vc_csv_col(c, "F_mod_N"), cg = vc_csv_col(c, "F_target_N");
    assert_true(ci >= 0 && cerr >= 0 && ct >= 0 && cm >= 0 && cg >= 0);
    double se = 0, pe = 0, im = 0, si2 = 0;
    for (int r = 0; r < c->n_rows; r++) {
        double ev = vc_csv_at(c, r, cerr), i = vc_csv_at(c, r, ci);
        se += ev * ev;
        pe = fmax(pe, fabs(ev));
        im = fmax(im, fabs(i));
        if (r > 0) {
            double i0 = vc_csv_at(c, r - 1, ci), h = vc_csv_at(c, r, ct) - vc_csv_at(c, r - 1, ct);
            si2 += 0.5 * h * (i0 * i0 + i * i);
        }
    }
    double dur = vc_csv_at(c, c->n_rows - 1, ct) - vc_csv_at(c, 0, ct);
    double rms = sqrt(se / c->n_rows);
    print_message("soft: force error %.4g N RMS (CSV %.4g), j_rms %.4g A/mm2 (trapezoid %.4g)\n",
                  vc_test_json_num(j, "force_rms_error_N"), rms, vc_test_json_num(j, "j_rms_A_per_mm2"),
                  218 * sqrt(si2 / dur) / (19.8 * 2.1));
    assert_true(fabs(rms - vc_test_json_num(j, "force_rms_error_N")) < 1e-9 * rms);
    assert_true(fabs(pe - vc_test_json_num(j, "force_peak_error_N")) < 1e-9 * pe);
    assert_true(im <= i_peak * (1 + 1e-12));
    double jr_trap = 218 * sqrt(si2 / dur) / (19.8 * 2.1);
    assert_true(fabs(jr_trap - vc_test_json_num(j, "j_rms_A_per_mm2")) < 1e-2 * jr_trap);
    /* eq. 8 against the profile file itself (same 0.1 ms grid): F_mod is its F and
     * F_mod - F_target = m (a + g) at every sample, m the plant's coil mass */
    const cJSON *pl = cJSON_GetObjectItem(j, "plant");
    double m = vc_test_json_num(pl, "mass_kg");
    vc_csv *pf = NULL;
    assert_int_equal(vc_csv_read("data/profiles/soft.csv", &pf, &e), VC_OK);
    int pa = vc_csv_col(pf, "a_m_per_s2"), pF = vc_csv_col(pf, "F_N");
    assert_true(pa >= 0 && pF >= 0);
    assert_int_equal(pf->n_rows, c->n_rows);
    for (int r = 0; r < c->n_rows; r++) {
        double F = vc_csv_at(pf, r, pF), a = vc_csv_at(pf, r, pa);
        assert_true(fabs(vc_csv_at(c, r, cm) - F) <= 1e-12 * (1 + fabs(F)));
        double gap = vc_csv_at(c, r, cm) - vc_csv_at(c, r, cg);
        assert_true(fabs(gap - m * (a + 9.80665)) <= 1e-9 * (1 + fabs(m * a)));
    }
    vc_csv_free(&pf);
    vc_csv_free(&c);
    cJSON_Delete(j);
    free(out);
    free(err);

    const char *figs[] = {"voltage", "force", "j"};
    for (int k = 0; k < 3; k++) {
        char png[512];
        snprintf(png, sizeof png, "%s/soft_%s.png", dir, figs[k]);
        assert_true(is_png(png));
    }
}

/* A limit just under the run's figure fails that check only: exit 4, the name in
 * failed_checks and on the summary line. */
static void test_transient_failed_check(void **state)
{
    (void)state;
    char args[1024], *out = NULL, *err = NULL;
    assert_int_equal(vc_test_vcoil_run("transient " DESIGN " --profile data/profiles/double-blow.csv --json",
                           &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double jr = vc_test_json_num(j, "j_rms_A_per_mm2");
    cJSON_Delete(j);
    free(out);
    free(err);
    snprintf(args, sizeof args,
             "transient " DESIGN " --profile data/profiles/double-blow.csv --set 'limits.j_rms_max=%.6g A/mm2' --json",
             0.99 * jr);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 4);
    j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(cJSON_IsFalse(cJSON_GetObjectItem(j, "pass")));
    const cJSON *f = cJSON_GetObjectItem(j, "failed_checks");
    assert_int_equal(cJSON_GetArraySize(f), 1);
    assert_string_equal(cJSON_GetArrayItem(f, 0)->valuestring, "j_rms");
    assert_non_null(strstr(err, "FAIL: j_rms"));
    cJSON_Delete(j);
    free(out);
    free(err);
    /* just above: passes */
    snprintf(args, sizeof args,
             "transient " DESIGN " --profile data/profiles/double-blow.csv --set 'limits.j_rms_max=%.6g A/mm2'",
             1.01 * jr);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    free(out);
    free(err);
}

/* The plant's L where plant.l is auto: the FEM's incremental L with the end turns, the
 * same number `vcoil fem` reports (two commands, one solve each); --l-analytic gives
 * the analytic model's (`vcoil model`), and a design's plant.l is taken as given. The
 * controller's L (control.l auto) is the device's model: the FEM's, or with
 * --l-analytic the analytic one - never plant.l, the simulated actuator's. */
static void test_transient_plant_l(void **state)
{
    (void)state;
    char *out = NULL, *err = NULL;
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --current design --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double L_fem = vc_test_json_num(j, "L_incremental_total_H");
    cJSON_Delete(j);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --json", &out, &err), 0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    double L_model = vc_test_json_num(j, "L_H");
    cJSON_Delete(j);
    free(out);
    free(err);
    assert_true(L_fem > 3e-3 && L_fem < 6e-3 && fabs(L_fem / L_model - 1) > 0.2);
    static const char *const args[3] = {"", " --l-analytic", " --set plant.l=10.64mH"};
    const double want[3] = {L_fem, L_model, 10.64e-3};
    static const char *const source[3] = {"fem", "analytic", "plant.l"};
    const double want_ctl[3] = {L_fem, L_model, L_fem};
    for (int k = 0; k < 3; k++) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "transient " DESIGN " --profile soft --json%s", args[k]);
        int rc = vc_test_vcoil_run(cmd, &out, &err);
        assert_true(rc == 0 || rc == 4);
        j = cJSON_Parse(out);
        assert_non_null(j);
        const cJSON *pl = cJSON_GetObjectItem(j, "plant"), *ct = cJSON_GetObjectItem(j, "controller");
        assert_true(fabs(vc_test_json_num(pl, "L_H") / want[k] - 1) < 1e-12);
        assert_string_equal(cJSON_GetObjectItem(pl, "L_source")->valuestring, source[k]);
        assert_true(fabs(vc_test_json_num(ct, "L_H") / want_ctl[k] - 1) < 1e-12);
        cJSON_Delete(j);
        free(out);
        free(err);
    }
}

/* The turns sweep: 16 rows N = 90..390; each row passes exactly when its demanded
 * voltage and peak current are within the drive's 15 V and 2 A (the design sets no
 * other limit that binds); the passing list is those rows; N i_peak stays within 5 %
 * where the current is not clamped (the same force needs the same ampere-turns, F =
 * Kf i with Kf proportional to N); V_peak is convex in N there; both limits bind at
 * the ends of the range; and the N = 250 row equals a single `--set coil.turns=250`
 * run to the last digit. With --l-analytic, so that plant and controller have the same
 * L at every N: with the FEM's plant L (4.58 mH at 218 turns) against the controller's
 * analytic 7.15 mH, the feed-forward's L di/dt error grows with N and N i_peak with it
 * (+9.7 % at 390 turns). */
static void test_transient_sweep(void **state)
{
    (void)state;
    char *out = NULL, *err = NULL;
    assert_int_equal(vc_test_vcoil_run("transient " DESIGN " --profile data/profiles/double-blow.csv "
                           "--sweep coil.turns=90:390:16 --l-analytic --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    const cJSON *rows = cJSON_GetObjectItem(j, "rows"), *passing = cJSON_GetObjectItem(j, "passing");
    assert_int_equal(cJSON_GetArraySize(rows), 16);
    int np = 0;
    double ni0 = 0, Vs[16], Is[16], row250[3] = {0};
    int pass250 = -1;
    for (int k = 0; k < 16; k++) {
        const cJSON *row = cJSON_GetArrayItem(rows, k), *res = cJSON_GetObjectItem(row, "result");
        double N = vc_test_json_num(row, "value"), V = vc_test_json_num(res, "V_peak_V"), i = vc_test_json_num(res, "i_peak_A");
        assert_true(fabs(N - (90 + 20 * k)) < 1e-9);
        int pass = cJSON_IsTrue(cJSON_GetObjectItem(res, "pass"));
        assert_int_equal(pass, V <= 15.0 && i <= 2.0);
        if (pass) {
            assert_true(np < cJSON_GetArraySize(passing));
            assert_true(cJSON_GetArrayItem(passing, np)->valuedouble == N);
            np++;
        }
        if (ni0 == 0 && i < 2.0) /* the first row the drive's 2 A does not hold */
            ni0 = N * i;
        if (ni0 > 0 && i < 2.0)
            assert_true(fabs(N * i - ni0) < 0.05 * ni0);
        Vs[k] = V;
        Is[k] = i;
        if (N == 250) {
            row250[0] = V;
            row250[1] = i;
            row250[2] = vc_test_json_num(res, "force_rms_error_N");
            pass250 = pass;
        }
    }
    assert_int_equal(np, cJSON_GetArraySize(passing));
    /* V(t; N) = a(t) + N b(t): R i is independent of N (R ~ N, i ~ 1/N), L di/dt and
     * Kf v grow as N; so V_peak(N) = max_t |a + N b| is convex in N (2 mV: the mass
     * and dead time are not exactly of that form), and it grows at large N */
    int fails_i = 0, fails_v = 0;
    for (int k = 1; k < 15; k++)
        if (Is[k - 1] < 2.0 && Is[k] < 2.0 && Is[k + 1] < 2.0)
            assert_true(Vs[k - 1] - 2 * Vs[k] + Vs[k + 1] > -2e-3);
    for (int k = 0; k < 16; k++) {
        fails_i += Is[k] > 2.0;
        fails_v += Vs[k] > 15.0;
    }
    assert_true(Vs[15] > Vs[1]);
    /* the range shows both sides of the trade-off: too few turns need more than 2 A,
     * too many more than 15 V */
    assert_true(fails_i > 0 && fails_v > 0 && np > 0);
    assert_non_null(strstr(err, "passing turns"));
    cJSON_Delete(j);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("transient " DESIGN " --profile data/profiles/double-blow.csv "
                           "--set coil.turns=250 --l-analytic --json", &out, &err), pass250 ? 0 : 4);
    j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(vc_test_json_num(j, "V_peak_V") == row250[0]);
    assert_true(vc_test_json_num(j, "i_peak_A") == row250[1]);
    assert_true(vc_test_json_num(j, "force_rms_error_N") == row250[2]);
    cJSON_Delete(j);
    free(out);
    free(err);
}

/* Bad command lines are refused with a message: usage errors exit 1, a bad profile 2. */
static void test_transient_bad_input(void **state)
{
    (void)state;
    struct {
        const char *args;
        int rc;
        const char *msg;
    } cases[] = {
        {"transient " DESIGN, 1, "needs --profile"},
        {"transient " DESIGN " --profile soft --sweep coil.turns=150:300", 1, "--sweep"},
        {"transient " DESIGN " --profile soft --sweep nosuch.key=1:2:3", 1, "unknown design key"},
        {"transient " DESIGN " --profile soft --filter median", 1, "--filter"},
        {"transient " DESIGN " --profile /nonexistent/p.csv", 2, "p.csv"},
        {"transient " DESIGN " --profile soft --kfx data/bench/r.csv", 2, "needs x_m and Kf_N_per_A"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char *out = NULL, *err = NULL;
        int rc = vc_test_vcoil_run(cases[k].args, &out, &err);
        if (rc != cases[k].rc || !strstr(err, cases[k].msg))
            print_message("%s: exit %d, stderr: %s\n", cases[k].args, rc, err);
        assert_int_equal(rc, cases[k].rc);
        assert_non_null(strstr(err, cases[k].msg));
        free(out);
        free(err);
    }
}

/* i_peak_A of `vcoil transient DESIGN --profile PROF SETS --json`; *ferr the RMS force
 * error; stderr into *text when asked. */
static double tran_peak(const char *design, const char *prof, const char *sets, double *ferr,
                        char **text)
{
    char args[2048], *out = NULL, *err = NULL;
    snprintf(args, sizeof args, "transient '%s' --profile '%s' %s --json", design, prof, sets);
    int rc = vc_test_vcoil_run(args, &out, &err);
    if (rc != 0)
        print_message("%s: exit %d: %s\n", args, rc, err);
    assert_int_equal(rc, 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double i = vc_test_json_num(j, "i_peak_A");
    *ferr = vc_test_json_num(j, "force_rms_error_N");
    cJSON_Delete(j);
    free(out);
    if (text)
        *text = err;
    else
        free(err);
    return i;
}

/* plant.kfx: a design naming a Kf(x) table runs its plant (and the controller's
 * compensation, as `vcoil firmware` writes the header) on that table. A table of 0.9
 * times the FEM's Kf (the device's, which the plant takes without a table) at every
 * point must deliver the same force with 1/0.9 the
 * current. Hand calculation: the key held at x = 0 (v = 0: no back-EMF) under
 * F = 20 sin^2(pi t / 0.2 s) N, no dead time and no sensor noise, so the ZOH-exact law
 * reaches each update's i_ref = F_act / Kf (eq. 5, 8); i_peak = (20 N - m g) / Kf, and
 * with the table (20 N - m g) / (0.9 Kf). Only the coil's heating (R rises with i^2,
 * the controller keeps R at 20 degC) separates them: 1e-4 allowed. */
static void test_transient_design_kfx(void **state)
{
    (void)state;
    char *out = NULL, *err = NULL;
    assert_int_equal(vc_test_vcoil_run("model " DESIGN " --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double m = vc_test_json_num(j, "mass_kg");
    cJSON_Delete(j);
    free(out);
    free(err);
    /* the device's Kf: the FEM at rest with the design current (at 0 A the half model's
     * Kf, off the field's centre, differs by ~4e-4: the coil's own field in the iron) */
    assert_int_equal(vc_test_vcoil_run("fem " DESIGN " --current design --json", &out, &err), 0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    double kf = vc_test_json_num(j, "Kf_N_per_A");
    cJSON_Delete(j);
    free(out);
    free(err);

    char path[512], design[512], prof[512];
    snprintf(path, sizeof path, "%s/k09.csv", dir);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fprintf(fp, "x_m,Kf_N_per_A\n");
    for (int k = 0; k <= 16; k++)
        fprintf(fp, "%.6g,%.17g\n", -8e-3 + 1e-3 * k, 0.9 * kf);
    fclose(fp);
    snprintf(prof, sizeof prof, "%s/held.csv", dir);
    assert_non_null(fp = fopen(prof, "w"));
    fprintf(fp, "t_s,x_m,F_N\n");
    for (int k = 0; k <= 2000; k++) {
        double t = 1e-4 * k, s = sin(M_PI * t / 0.2);
        fprintf(fp, "%.6g,0,%.17g\n", t, 20 * s * s);
    }
    fclose(fp);
    /* the design names the table relative to its own folder */
    char *text = NULL;
    size_t len = 0;
    vc_error e;
    assert_int_equal(vc_file_read_all(DESIGN, &text, &len, &e), VC_OK);
    snprintf(design, sizeof design, "%s/kd.ini", dir);
    assert_non_null(fp = fopen(design, "w"));
    fprintf(fp, "%s\n[plant]\nkfx = k09.csv\n", text);
    fclose(fp);
    free(text);

    const char *quiet = "--set drive.dead_time=0 --set sensors.noise=0";
    double e0, e1;
    char *msg = NULL;
    double i0 = tran_peak(DESIGN, prof, quiet, &e0, NULL);
    double i1 = tran_peak(design, prof, quiet, &e1, &msg);
    double hand = (20 - m * 9.80665) / kf;
    print_message("held key: i_peak %.6g A (hand %.6g A), with 0.9 Kf(x) %.6g A: ratio %.6g (1/0.9 = %.6g)\n",
                  i0, hand, i1, i1 / i0, 1 / 0.9);
    assert_true(vc_test_reldiff(i0, hand) < 1e-3);
    assert_true(vc_test_reldiff(i1 / i0, 1 / 0.9) < 1e-4);
    assert_true(vc_test_reldiff(e1, e0) < 1e-3); /* the same force delivered */
    assert_non_null(strstr(msg, "plant.kfx = "));
    free(msg);
    /* an explicit --kfx outranks the design's table: with the model's own Kf again
     * the current is the design's without a table */
    snprintf(path, sizeof path, "%s/k10.csv", dir);
    assert_non_null(fp = fopen(path, "w"));
    fprintf(fp, "x_m,Kf_N_per_A\n-0.008,%.17g\n0.008,%.17g\n", kf, kf);
    fclose(fp);
    char sets[1024];
    snprintf(sets, sizeof sets, "%s --kfx '%s' --kfx-comp", quiet, path);
    double i2 = tran_peak(design, prof, sets, &e1, NULL);
    assert_true(vc_test_reldiff(i2, i0) < 1e-9);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_transient_soft),
        cmocka_unit_test(test_transient_failed_check),
        cmocka_unit_test(test_transient_sweep),
        cmocka_unit_test(test_transient_plant_l),
        cmocka_unit_test(test_transient_bad_input),
        cmocka_unit_test(test_transient_design_kfx),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
