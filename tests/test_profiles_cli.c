/* test_profiles_cli.c - `vcoil profile gen|check` end to end, running the binary:
 * exit codes, the CSV written, and the JSON keys SPEC.md promises. Plots are not drawn
 * here (fontconfig's caches look like leaks to ASan). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli/cli.h" /* the exit codes */
#include "core/fileio.h"
#include "profiles/profiles.h"
#include "testutil.h"

/* Run the binary with argc words (the first "profile"); returns the exit code and
 * the captured stdout (malloc'd, caller frees). */
static int run(char **out, int argc, ...)
{
    const char *argv[32];
    va_list ap;
    va_start(ap, argc);
    for (int i = 0; i < argc && i < 32; i++)
        argv[i] = va_arg(ap, const char *);
    va_end(ap);
    char *o = NULL;
    int rc = vc_test_vcoil_argv(argc < 32 ? argc : 32, argv, &o, NULL);
    assert_non_null(o);
    if (out)
        *out = o;
    else
        free(o);
    return rc;
}

static void test_gen_and_check(void **state)
{
    (void)state;
    char csv[] = "/tmp/vc_cli_softXXXXXX";
    int fd = mkstemp(csv);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(run(NULL, 4, "profile", "gen", "soft", "-o"), VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 5, "profile", "gen", "soft", "-o", csv), VC_EXIT_OK);
    vc_profile *p = NULL;
    assert_int_equal(vc_profile_load(csv, NULL, &p, NULL), VC_OK);
    assert_int_equal(p->n, 2001);
    vc_profile_free(&p);

    char *out = NULL;
    assert_int_equal(run(&out, 5, "profile", "check", csv, "--json", "--paper"), VC_EXIT_OK);
    cJSON *j = cJSON_Parse(out);
    free(out);
    assert_non_null(j);
    const char *keys[] = {"duration_s", "F_peak_N", "F_rms_N", "dFdt_peak_N_per_s",
                          "v_peak_m_per_s", "a_peak_m_per_s2", "F_act_sq_integral_N2s", "E_j_J"};
    for (int k = 0; k < 8; k++)
        assert_true(cJSON_IsNumber(cJSON_GetObjectItem(j, keys[k])));
    double ej = cJSON_GetObjectItem(j, "E_j_J")->valuedouble;
    assert_true(fabs(ej / 0.036 - 1.0) < 0.3);
    assert_true(fabs(cJSON_GetObjectItem(j, "duration_s")->valuedouble - 0.2) < 1e-9);
    cJSON_Delete(j);

    /* with the default design: E_j from the analytic model's R and Kf */
    assert_int_equal(run(&out, 6, "profile", "check", csv, "--json", "--design",
                         "data/designs/grand_key.ini"),
                     VC_EXIT_OK);
    j = cJSON_Parse(out);
    free(out);
    assert_non_null(j);
    assert_true(cJSON_IsNumber(cJSON_GetObjectItem(j, "E_j_J")));
    assert_true(cJSON_GetObjectItem(j, "E_j_J")->valuedouble > 0.0);
    cJSON_Delete(j);
    unlink(csv);
}

/* profile check --design on the shipped soft and double-blow profiles: E_j of the
 * design's own model (E_j_J, R/Kf^2 of the analytic model with its coil mass) and of
 * the paper's actuator (R 10.78 ohm, Kf 32.7 N/A, 70 g), the latter within 30 % of
 * Table 1. Recomputed here from the file with the paper's figures, so a check that
 * fell back on the design's actuator or coil mass would fail (the design's R/Kf^2 is
 * 0.0069 against the paper's 0.0101). The human summary names Table 1. */
static void test_check_design_table1(void **state)
{
    (void)state;
    const char *files[2] = {"data/profiles/soft.csv", "data/profiles/double-blow.csv"};
    const double table1[2] = {0.036, 0.11};
    for (int k = 0; k < 2; k++) {
        char *out = NULL;
        assert_int_equal(run(&out, 6, "profile", "check", files[k], "--json", "--design",
                             "data/designs/grand_key.ini"),
                         VC_EXIT_OK);
        cJSON *j = cJSON_Parse(out);
        free(out);
        assert_non_null(j);
        cJSON *pa = cJSON_GetObjectItem(j, "paper_actuator");
        cJSON *t1 = cJSON_GetObjectItem(j, "table1");
        assert_non_null(pa);
        assert_non_null(t1);
        vc_profile *p = NULL;
        assert_int_equal(vc_profile_load(files[k], NULL, &p, NULL), VC_OK);
        vc_profile_summary s;
        vc_profile_summarize(p, 0.070, VC_GRAVITY_M_PER_S2, &s);
        double ej = 10.78 / (32.7 * 32.7) * s.F_act_sq_integral_N2s;
        vc_profile_free(&p);
        double ej_paper = cJSON_GetObjectItem(pa, "E_j_J")->valuedouble;
        double ej_design = cJSON_GetObjectItem(j, "E_j_J")->valuedouble;
        assert_true(fabs(ej_paper / ej - 1.0) < 1e-12);
        assert_true(fabs(ej_paper / table1[k] - 1.0) < 0.3);
        assert_true(fabs(cJSON_GetObjectItem(t1, "E_j_J")->valuedouble - table1[k]) < 1e-15);
        assert_true(fabs(cJSON_GetObjectItem(t1, "paper_actuator_ratio")->valuedouble -
                         ej_paper / table1[k]) < 1e-12);
        assert_true(fabs(ej_design / ej_paper - 1.0) > 0.1); /* a different actuator */
        cJSON_Delete(j);
        assert_int_equal(run(&out, 5, "profile", "check", files[k], "--design",
                             "data/designs/grand_key.ini"),
                         VC_EXIT_OK);
        assert_non_null(strstr(out, "E_j paper actuator"));
        assert_non_null(strstr(out, "paper Table 1 ("));
        free(out);
    }
}

/* Same input, same bytes: `profile gen double-blow` twice writes identical files. */
static void test_gen_reproducible(void **state)
{
    (void)state;
    char a[] = "/tmp/vc_cli_rep_aXXXXXX", b[] = "/tmp/vc_cli_rep_bXXXXXX";
    int fa = mkstemp(a), fb = mkstemp(b);
    assert_true(fa >= 0 && fb >= 0);
    close(fa);
    close(fb);
    assert_int_equal(run(NULL, 5, "profile", "gen", "double-blow", "-o", a), VC_EXIT_OK);
    assert_int_equal(run(NULL, 5, "profile", "gen", "double-blow", "-o", b), VC_EXIT_OK);
    long n = vc_test_same_bytes(a, b);
    assert_true(n > 100000); /* 5001 rows */
    unlink(a);
    unlink(b);
}

static void test_gen_usage(void **state)
{
    (void)state;
    assert_int_equal(run(NULL, 1, "profile"), VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 2, "profile", "--help"), VC_EXIT_OK);
    assert_int_equal(run(NULL, 2, "profile", "bogus"), VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 5, "profile", "gen", "loud", "-o", "/tmp/x.csv"), VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 3, "profile", "gen", "soft"), VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 7, "profile", "gen", "soft", "-o", "/tmp/x.csv", "--touch", "struck"),
                     VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 9, "profile", "gen", "custom", "-o", "/tmp/x.csv", "--touch",
                         "hit", "--velocity", "0.3 m/s"),
                     VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 7, "profile", "gen", "custom", "-o", "/tmp/x.csv", "--velocity",
                         "0.3 m"),
                     VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 7, "profile", "gen", "soft", "-o", "/tmp/x.csv", "--action",
                         "/nonexistent.ini"),
                     VC_EXIT_INPUT);
    assert_int_equal(run(NULL, 4, "profile", "check", "a.csv", "--R"), VC_EXIT_USAGE);
}

static void test_custom_pressed(void **state)
{
    (void)state;
    char csv[] = "/tmp/vc_cli_custXXXXXX";
    int fd = mkstemp(csv);
    assert_true(fd >= 0);
    close(fd);
    char *out = NULL;
    assert_int_equal(run(&out, 10, "profile", "gen", "custom", "-o", csv, "--touch", "pressed",
                         "--velocity", "400 mm/s", "--json"),
                     VC_EXIT_OK);
    cJSON *j = cJSON_Parse(out);
    free(out);
    assert_non_null(j);
    assert_string_equal(cJSON_GetObjectItem(j, "kind")->valuestring, "custom");
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(j, "hammer_strike_m_per_s")), 1);
    cJSON_Delete(j);
    unlink(csv);
}

/* The PZM under the falling mass: the JSON names the action and touch, the escape
 * is 2.47 mm from the string (the regulation), and --events writes the table with
 * the impact at 0 ms; --mass needs --touch mass, --velocity does not go with it. */
static void test_pzm_mass_events(void **state)
{
    (void)state;
    char csv[] = "/tmp/vc_cli_pzmXXXXXX", ev[] = "/tmp/vc_cli_evXXXXXX";
    int fa = mkstemp(csv), fb = mkstemp(ev);
    assert_true(fa >= 0 && fb >= 0);
    close(fa);
    close(fb);
    char *out = NULL;
    assert_int_equal(run(&out, 14, "profile", "gen", "custom", "-o", csv, "--action",
                         "data/actions/stein.ini", "--touch", "mass", "--mass", "400 g",
                         "--events", ev, "--json"),
                     VC_EXIT_OK);
    cJSON *j = cJSON_Parse(out);
    free(out);
    assert_non_null(j);
    assert_string_equal(cJSON_GetObjectItem(j, "action")->valuestring, "pzm");
    assert_string_equal(cJSON_GetObjectItem(j, "touch")->valuestring, "mass");
    double d = cJSON_GetObjectItem(j, "escape_hammer_string_m")->valuedouble;
    assert_true(fabs(d - 2.5e-3) < 3e-4);
    cJSON_Delete(j);
    char *text = NULL;
    size_t len = 0;
    assert_int_equal(vc_file_read_all(ev, &text, &len, NULL), VC_OK);
    assert_non_null(strstr(text, "contact,t_on_s,t_off_s,t_on_ms,t_off_ms\n"));
    assert_non_null(strstr(text, "beak-pawl lip,"));
    assert_non_null(strstr(text, "event:impact,"));
    assert_non_null(strstr(text, ",0.0000,\n"));
    free(text);
    unlink(csv);
    unlink(ev);
    assert_int_equal(run(NULL, 7, "profile", "gen", "custom", "-o", "/tmp/x.csv", "--mass", "400 g"),
                     VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 9, "profile", "gen", "custom", "-o", "/tmp/x.csv", "--touch",
                         "mass", "--velocity", "0.3"),
                     VC_EXIT_USAGE);
    assert_int_equal(run(NULL, 7, "profile", "gen", "custom", "-o", "/tmp/x.csv", "--touch", "hit"),
                     VC_EXIT_USAGE);
    /* regulate refuses the grand */
    assert_int_equal(run(NULL, 4, "profile", "regulate", "--action", "data/actions/grand.ini"),
                     VC_EXIT_INPUT);
    /* and an output it would not write (it only prints the study): a usage error, no file */
    const char *const outs[][2] = {{"--plot", "/tmp/vc_regulate.png"},
                                   {"--events", "/tmp/vc_regulate.csv"},
                                   {"-o", "/tmp/vc_regulate.csv"}};
    for (int k = 0; k < 3; k++) {
        unlink(outs[k][1]);
        assert_int_equal(run(NULL, 4, "profile", "regulate", outs[k][0], outs[k][1]),
                         VC_EXIT_USAGE);
        assert_int_equal(access(outs[k][1], F_OK), -1);
    }
}

/* Stein's struck soft touch: the hammer outruns the pawl and reaches the string before
 * the beak passes the lip's corner (seed 001 4.2.3), so the model's geometric escapement
 * comes after string contact. The summary names it so (it printed "let-off" after the
 * strike); the grand's soft touch keeps its let-off before string contact. */
static void test_pzm_outrun_named(void **state)
{
    (void)state;
    char csv[] = "/tmp/vc_cli_outrunXXXXXX";
    int fd = mkstemp(csv);
    assert_true(fd >= 0);
    close(fd);
    char *err = NULL;
    const char *argv[] = {"profile", "gen", "soft", "-o", csv, "--action", "data/actions/stein.ini"};
    assert_int_equal(vc_test_vcoil_argv(7, argv, &err, NULL), VC_EXIT_OK);
    assert_non_null(err);
    const char *g = strstr(err, "geometric escapement at ");
    const char *c = strstr(err, "string contact at ");
    assert_non_null(g);
    assert_non_null(c);
    assert_null(strstr(err, "let-off at"));
    double t_g = atof(g + strlen("geometric escapement at "));
    double t_c = atof(c + strlen("string contact at "));
    const char *l = strstr(g, "left the lip at ");
    assert_non_null(l);
    double t_l = atof(l + strlen("left the lip at "));
    assert_true(t_l < t_c && t_c < t_g); /* outrun, strike, then the corner */
    free(err);
    const char *grand[] = {"profile", "gen", "soft", "-o", csv};
    err = NULL;
    assert_int_equal(vc_test_vcoil_argv(5, grand, &err, NULL), VC_EXIT_OK);
    const char *lo = strstr(err, "let-off at ");
    c = strstr(err, "string contact at ");
    assert_non_null(lo);
    assert_non_null(c);
    assert_null(strstr(err, "geometric escapement"));
    assert_true(atof(lo + strlen("let-off at ")) < atof(c + strlen("string contact at ")));
    free(err);
    unlink(csv);
}

/* data/designs/viennese_key.ini, the grand key's hardware with the PZM's profiles, runs
 * through the pipeline: both profiles sized and rendered by the firmware loop within
 * the drive's 15 V and 2 A (the transient checks pass), their E_j positive and the
 * falling mass's peak force (the beak's shock) above the soft touch's. */
static void test_viennese_run(void **state)
{
    (void)state;
    char dir[] = "/tmp/vc_vienneseXXXXXX";
    assert_non_null(mkdtemp(dir));
    char *out = NULL;
    assert_int_equal(run(&out, 5, "run", "data/designs/viennese_key.ini", "-o", dir, "--json"),
                     VC_EXIT_OK);
    cJSON *j = cJSON_Parse(out);
    free(out);
    assert_non_null(j);
    cJSON *pr = cJSON_GetObjectItem(j, "profiles"), *tr = cJSON_GetObjectItem(j, "transient");
    assert_int_equal(cJSON_GetArraySize(pr), 2);
    assert_int_equal(cJSON_GetArraySize(tr), 2);
    double Fpk[2];
    for (int k = 0; k < 2; k++) {
        cJSON *p = cJSON_GetArrayItem(pr, k), *t = cJSON_GetArrayItem(tr, k);
        assert_non_null(strstr(cJSON_GetObjectItem(p, "name")->valuestring, "stein-"));
        Fpk[k] = cJSON_GetObjectItem(p, "F_peak_N")->valuedouble;
        assert_true(cJSON_GetObjectItem(p, "E_j_J")->valuedouble > 0.0);
        assert_true(cJSON_IsTrue(cJSON_GetObjectItem(t, "pass")));
        assert_true(cJSON_GetObjectItem(t, "V_peak_V")->valuedouble < 15.0);
        assert_true(cJSON_GetObjectItem(t, "i_peak_A")->valuedouble < 2.0);
    }
    assert_true(Fpk[1] > Fpk[0]);
    cJSON_Delete(j);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

static void test_check_rejects(void **state)
{
    (void)state;
    char csv[] = "/tmp/vc_cli_badXXXXXX";
    int fd = mkstemp(csv);
    assert_true(fd >= 0);
    const char *text = "t_s,x_m,F_N\n0,0,0\n1e-3,0,0\n2e-3,nan,0\n3e-3,0,0\n";
    assert_true(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    assert_int_equal(run(NULL, 3, "profile", "check", csv), VC_EXIT_INPUT);
    unlink(csv);
    assert_int_equal(run(NULL, 3, "profile", "check", "/nonexistent.csv"), VC_EXIT_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gen_and_check),
        cmocka_unit_test(test_check_design_table1),
        cmocka_unit_test(test_gen_reproducible),
        cmocka_unit_test(test_gen_usage),
        cmocka_unit_test(test_custom_pressed),
        cmocka_unit_test(test_check_rejects),
        cmocka_unit_test(test_pzm_mass_events),
        cmocka_unit_test(test_pzm_outrun_named),
        cmocka_unit_test(test_viennese_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
