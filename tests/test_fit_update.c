/* test_fit_update.c - fits accumulate in a .fitted.ini: kf then r keeps kf, a later
 * dynamic says what it replaces, every value names its record and date, concurrent
 * updates lose nothing (flock), and hall / kfx results reach the firmware header. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "app/app.h"
#include "control/control.h"
#include "core/design.h"
#include "core/fileio.h"
#include "fit/fit.h"
#include "testutil.h"

/* A fresh folder with a copy of grand_key.ini as s.ini. */
static void fresh_design(char *dir, char *design, size_t size)
{
    strcpy(dir, "/tmp/vcfit_updXXXXXX");
    assert_non_null(mkdtemp(dir));
    snprintf(design, size, "%s/s.ini", dir);
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all("data/designs/grand_key.ini", &text, NULL, &err), VC_OK);
    FILE *f = fopen(design, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    free(text);
}

static int fit_update(const char *kind, const char *csv, const char *design, char **out)
{
    const char *argv[] = {"fit", kind, csv, "--json", "--update", design};
    char *errs = NULL;
    int rc = vc_test_vcoil_argv(6, argv, out, &errs);
    /* the summary goes to stderr with --json: keep it as the text */
    if (out && *out && errs) {
        size_t a = strlen(*out), b = strlen(errs);
        char *both = malloc(a + b + 2);
        assert_non_null(both);
        memcpy(both, *out, a);
        both[a] = '\n';
        memcpy(both + a + 1, errs, b + 1);
        free(*out);
        *out = both;
    }
    free(errs);
    return rc;
}

static double json_param(const char *out, const char *key)
{
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double v = vc_test_json_num(j, key);
    cJSON_Delete(j);
    return v;
}

/* YYYY-MM-DDTHH:MM:SSZ right after the record's name in the value's comment. */
static void has_stamp(const char *text, const char *key_line_start, const char *csv)
{
    const char *p = strstr(text, key_line_start);
    if (!p)
        fail_msg("'%s' not in the fitted copy", key_line_start);
    if (*p == '\n')
        p++;
    const char *e = strchr(p, '\n');
    char line[600];
    snprintf(line, sizeof line, "%.*s", (int)(e ? e - p : (long)strlen(p)), p);
    char want[300];
    snprintf(want, sizeof want, "vcoil fit ");
    const char *q = strstr(line, csv);
    if (!strstr(line, want) || !q)
        fail_msg("'%s' names no record %s", line, csv);
    q += strlen(csv) + 1;
    int y, mo, d, h, mi, s;
    char z = 0;
    if (sscanf(q, "%4d-%2d-%2dT%2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &s, &z) != 7 || z != 'Z' ||
        y < 2024 || mo < 1 || mo > 12)
        fail_msg("'%s' has no date after the record", line);
}

/* kf then r: the kf values stay; dynamic then lists what it replaces. */
static void test_fits_accumulate(void **state)
{
    (void)state;
    char dir[64], design[128], fitted[160];
    fresh_design(dir, design, sizeof design);
    vc_fit_update_path(design, fitted, sizeof fitted);
    char *out = NULL;
    assert_int_equal(fit_update("kf", "data/bench/kf.csv", design, &out), 0);
    double kf = json_param(out, "Kf_N_per_A");
    assert_non_null(strstr(out, "wrote "));
    free(out);
    assert_int_equal(fit_update("r", "data/bench/r.csv", design, &out), 0);
    double r20 = json_param(out, "R_20degC_ohm");
    assert_non_null(strstr(out, "updated "));
    assert_null(strstr(out, "replaced plant")); /* r was auto: nothing replaced */
    free(out);
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
    assert_true(vc_test_reldiff(df->d.plant.kf_N_per_A, kf) < 1e-5);
    assert_true(vc_test_reldiff(df->d.control.kf_N_per_A, kf) < 1e-5);
    assert_true(vc_test_reldiff(df->d.plant.r_ohm, r20) < 1e-5);
    vc_design_free(&df);
    char *text = NULL;
    assert_int_equal(vc_file_read_all(fitted, &text, NULL, &err), VC_OK);
    const char *plant = strstr(text, "[plant]");
    assert_non_null(plant);
    has_stamp(plant, "\nkf = ", "data/bench/kf.csv");
    has_stamp(plant, "\nr = ", "data/bench/r.csv");
    free(text);
    /* dynamic overwrites kf and r, and says so with where the old values came from */
    assert_int_equal(fit_update("dynamic", "data/bench/dynamic.csv", design, &out), 0);
    double kfd = json_param(out, "Kf_N_per_A");
    char want[200];
    snprintf(want, sizeof want, "replaced plant.kf = %.6g N/A (vcoil fit kf data/bench/kf.csv", kf);
    if (!strstr(out, want))
        fail_msg("'%s' not in: %s", want, out);
    assert_non_null(strstr(out, "replaced plant.r = "));
    assert_null(strstr(out, "replaced plant.l")); /* l was auto */
    assert_null(strstr(out, "replaced control.kf")); /* same as plant.kf: said once */
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(j, "merged")));
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(j, "replaced")), 2);
    cJSON_Delete(j);
    free(out);
    assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
    assert_true(vc_test_reldiff(df->d.plant.kf_N_per_A, kfd) < 1e-5);
    vc_design_free(&df);
    /* the original design is untouched */
    assert_int_equal(vc_file_read_all(design, &text, NULL, &err), VC_OK);
    assert_null(strstr(text, "vcoil fit"));
    free(text);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* R from a record without temperature: the text and the fitted comment say 20 degC. */
static void test_r_assumes_20degC(void **state)
{
    (void)state;
    char dir[64], design[128], fitted[160], csv[160];
    fresh_design(dir, design, sizeof design);
    vc_fit_update_path(design, fitted, sizeof fitted);
    snprintf(csv, sizeof csv, "%s/r_not.csv", dir);
    FILE *f = fopen(csv, "w");
    assert_non_null(f);
    fprintf(f, "i_A,V_V\n");
    for (int j = 1; j <= 8; j++)
        fprintf(f, "%g,%.9g\n", 0.1 * j, 12.5 * 0.1 * j + 0.01 + 1e-3 * ((j * 7) % 5 - 2));
    fclose(f);
    char *out = NULL;
    assert_int_equal(fit_update("r", csv, design, &out), 0);
    assert_non_null(strstr(out, "assumed at 20 degC"));
    free(out);
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all(fitted, &text, NULL, &err), VC_OK);
    assert_non_null(strstr(text, "no T_degC in the record: taken at 20 degC"));
    free(text);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static pid_t spawn_fit(const char *kind, const char *csv, const char *design)
{
    pid_t p = fork();
    if (p == 0) {
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        execl(vc_test_vcoil(), "vcoil", "fit", kind, csv, "--update", design, (char *)NULL);
        _exit(127);
    }
    return p;
}

/* Two updates of one fitted copy at once, 30 times: both exit 0 and both values are
 * in the copy every time (without the lock one read-modify-write loses the other). */
static void test_concurrent_updates(void **state)
{
    (void)state;
    char dir[64], design[128], fitted[160];
    fresh_design(dir, design, sizeof design);
    vc_fit_update_path(design, fitted, sizeof fitted);
    int lost = 0;
    for (int t = 0; t < 30; t++) {
        unlink(fitted);
        pid_t a = spawn_fit("kf", "data/bench/kf.csv", design);
        pid_t b = spawn_fit("l", "data/bench/l_step.csv", design);
        assert_true(a > 0 && b > 0);
        int sa = 0, sb = 0;
        assert_int_equal(waitpid(a, &sa, 0), a);
        assert_int_equal(waitpid(b, &sb, 0), b);
        assert_true(WIFEXITED(sa) && WEXITSTATUS(sa) == 0);
        assert_true(WIFEXITED(sb) && WEXITSTATUS(sb) == 0);
        vc_design_file *df = NULL;
        vc_error err;
        assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
        lost += !(df->d.plant.kf_N_per_A > 0) || !(df->d.plant.l_H > 0);
        vc_design_free(&df);
    }
    assert_int_equal(lost, 0);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* fit hall --update: sensors.hall_k / hall_x0, and the header's map reproduces the
 * fitted x = k s + x0 (k of the header times its gain). */
static void test_hall_reaches_firmware(void **state)
{
    (void)state;
    char dir[64], design[128], fitted[160];
    fresh_design(dir, design, sizeof design);
    vc_fit_update_path(design, fitted, sizeof fitted);
    char *out = NULL;
    assert_int_equal(fit_update("hall", "data/bench/hall_slow.csv", design, &out), 0);
    double k = json_param(out, "k_m_per_V2"), x0 = json_param(out, "x0_m");
    free(out);
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
    assert_true(vc_test_reldiff(df->d.sensors.hall_k_m_per_V2, k) < 1e-5);
    assert_true(fabs(df->d.sensors.hall_x0_m - x0) < 1e-11);
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    vc_fw_params fw, fw0;
    vc_tran_params pl;
    assert_int_equal(vc_ctl_from_design(&df->d, &co, &fw, &pl, &err), VC_OK);
    assert_true(vc_test_reldiff(fw.hall_k_per_V * fw.hall_gain_m_per_V, k) < 1e-5);
    assert_true(fabs(fw.hall_x0_m - x0) < 1e-11);
    vc_design_free(&df);
    /* the unfitted design keeps the nominal map 1/Vfs, x0 = 0 */
    assert_int_equal(vc_design_load(design, NULL, 0, &df, &err), VC_OK);
    assert_int_equal(vc_ctl_from_design(&df->d, &co, &fw0, &pl, &err), VC_OK);
    assert_true(vc_test_reldiff(fw0.hall_k_per_V, 1.0 / co.adc_fullscale_V) < 1e-12);
    assert_true(vc_test_reldiff(fw0.hall_k_per_V, fw.hall_k_per_V) > 0.1);
    vc_design_free(&df);
    /* and the header written by `vcoil firmware` carries it */
    char hdr[200], cmd[500];
    snprintf(hdr, sizeof hdr, "%s/p.h", dir);
    snprintf(cmd, sizeof cmd, "firmware %s -o %s", fitted, hdr);
    char *errs = NULL;
    assert_int_equal(vc_test_vcoil_run(cmd, &out, &errs), 0);
    assert_non_null(strstr(out, "Hall map from [sensors]"));
    free(out);
    free(errs);
    char *h = NULL;
    assert_int_equal(vc_file_read_all(hdr, &h, NULL, &err), VC_OK);
    const char *p = strstr(h, "VC_FW_HALL_K_PER_V");
    assert_non_null(p);
    double hk = strtod(p + strlen("VC_FW_HALL_K_PER_V"), NULL);
    assert_true(vc_test_reldiff(hk, fw.hall_k_per_V) < 1e-15);
    free(h);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* Swapped sensors give a negative k: refused, nothing written. */
static void test_hall_swapped_refused(void **state)
{
    (void)state;
    char dir[64], design[128], fitted[160];
    fresh_design(dir, design, sizeof design);
    vc_fit_update_path(design, fitted, sizeof fitted);
    const char *argv[] = {"fit", "hall", "data/bench/hall_slow.csv", "--columns",
                          "U_front_V=U_rear_V,U_rear_V=U_front_V", "--update", design};
    char *out = NULL, *errs = NULL;
    assert_int_equal(vc_test_vcoil_argv(7, argv, &out, &errs), 2);
    assert_non_null(strstr(errs, "sensors swapped"));
    assert_int_not_equal(access(fitted, F_OK), 0);
    free(out);
    free(errs);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* fit kfx --update: a table the fitted copy names (relative to its folder), which
 * `firmware` compensates with: its points are the fitted polynomial. */
static void test_kfx_reaches_firmware(void **state)
{
    (void)state;
    char dir[64], design[128], fitted[160];
    fresh_design(dir, design, sizeof design);
    vc_fit_update_path(design, fitted, sizeof fitted);
    char *out = NULL;
    assert_int_equal(fit_update("kfx", "data/bench/kfx.csv", design, &out), 0);
    free(out);
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
    assert_string_equal(df->d.plant.kfx, "s.kfx.csv");
    vc_app_firmware_opts fo;
    memset(&fo, 0, sizeof fo);
    vc_ctl_opts_default(&fo.co);
    char hdr[200];
    snprintf(hdr, sizeof hdr, "%s/p.h", dir);
    fo.out = hdr;
    vc_app_firmware_result res;
    if (vc_app_firmware(&df->d, fitted, &fo, &res, &err) != VC_OK)
        fail_msg("%s", err.msg);
    assert_true(res.fw.kfx_n >= 2);
    /* the same record fitted here: the header's points lie on its Kf(x) */
    vc_csv *c = NULL;
    assert_int_equal(vc_fit_record_read(VC_FIT_KFX, "data/bench/kfx.csv", NULL, &c, &err), VC_OK);
    vc_fit_data d;
    assert_int_equal(vc_fit_data_from_csv(VC_FIT_KFX, c, &d, NULL, &err), VC_OK);
    vc_fit_options o;
    vc_fit_options_default(&o);
    vc_fit_result *r = NULL;
    assert_int_equal(vc_fit_run(VC_FIT_KFX, &d, &o, &r, &err), VC_OK);
    assert_true(fabs(res.fw.kfx_y0_m - r->kfx.x_min) < 1e-12);
    for (int j = 0; j < res.fw.kfx_n; j++) {
        double y = res.fw.kfx_y0_m + j * res.fw.kfx_dy_m;
        assert_true(vc_test_reldiff(res.fw.kfx_N_per_A[j], vc_fit_kfx_eval(r, y)) < 1e-9);
    }
    vc_fit_result_free(&r);
    vc_csv_free(&c);
    vc_design_free(&df);
    /* a table that is gone is an error naming the key */
    char table[200];
    snprintf(table, sizeof table, "%s/s.kfx.csv", dir);
    assert_int_equal(unlink(table), 0);
    assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
    assert_int_not_equal(vc_app_firmware(&df->d, fitted, &fo, &res, &err), VC_OK);
    assert_non_null(strstr(err.msg, "plant.kfx"));
    vc_design_free(&df);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* The INI lookup behind "replaced": value and comment of a key in its section only. */
static void test_ini_lookup(void **state)
{
    (void)state;
    const char *t = "[control]\nkf = 1 N/A ; ctl\n[ Plant ]\n; c\n  KF = 35.7 N/A ; from x\n"
                    "r=auto\n";
    char v[64], n[64];
    assert_true(vc_fit_ini_lookup(t, "plant.kf", v, sizeof v, n, sizeof n));
    assert_string_equal(v, "35.7 N/A");
    assert_string_equal(n, "from x");
    assert_true(vc_fit_ini_lookup(t, "plant.r", v, sizeof v, n, sizeof n));
    assert_string_equal(v, "auto");
    assert_string_equal(n, "");
    assert_false(vc_fit_ini_lookup(t, "plant.l", v, sizeof v, n, sizeof n));
    assert_false(vc_fit_ini_lookup(t, "sensors.kf", v, sizeof v, n, sizeof n));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ini_lookup),
        cmocka_unit_test(test_fits_accumulate),
        cmocka_unit_test(test_r_assumes_20degC),
        cmocka_unit_test(test_concurrent_updates),
        cmocka_unit_test(test_hall_reaches_firmware),
        cmocka_unit_test(test_hall_swapped_refused),
        cmocka_unit_test(test_kfx_reaches_firmware),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
