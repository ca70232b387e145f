/* test_control_firmware.c - the firmware header round trip and the host firmware build:
 * `vcoil firmware` writes actuator_params.h, tests/firmware/fw_host.c is compiled with
 * `cc` against only that header and src/firmware/vc_fw.c (no -lm), it reads back every
 * parameter bit for bit, and it replays a simulator trace (sensor ADC counts with
 * noise, F_mod per update) giving every PWM command bit for bit. A single-precision
 * build (VC_FW_REAL=float) stays within 1e-3 of the commands. The same through the
 * command line on the shipped double-blow profile, and a one-ulp change of a header
 * value is caught. */
#define _DEFAULT_SOURCE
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
#include <sys/stat.h>
#include <unistd.h>

#include "control/control.h"
#include "core/fileio.h"
#include "testutil.h"

/* The command under test, compiled in from its sources (libvcoil.a holds no CLI code). */
#include "cli/cli_common.c"
#include "cli/cmd_firmware.c"

#define DESIGN "data/designs/grand_key.ini"

static char dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/vctest_fw_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return vc_test_rmtree(dir);
}

/* What fw_host --dump prints, from the in-memory parameters. */
static char *expected_dump(const vc_fw_params *P)
{
    size_t cap = 1 << 16, len = 0;
    char *b = malloc(cap);
    assert_non_null(b);
#define OUT(...) len += (size_t)snprintf(b + len, cap - len, __VA_ARGS__)
    OUT("kf %a\nr %a\nl %a\nmass %a\ng %a\nsupply %a\nimax %a\ndead %a\n", P->kf_N_per_A, P->r_ohm,
        P->l_H, P->mass_kg, P->g_m_per_s2, P->supply_V, P->current_max_A, P->dead_comp);
    OUT("ts %a\ntu %a\nlsb %a\nhk %a\nhx0 %a\nhg %a\n", P->sample_period_s, P->update_period_s,
        P->adc_lsb_V, P->hall_k_per_V, P->hall_x0_m, P->hall_gain_m_per_V);
    OUT("filter %d\nwindow %d\nlaw %d\nE %a\nkr %a\n", P->filter, P->window, P->law, P->zoh_E,
        P->kal_r_m2);
    for (int j = 0; j < P->window; j++)
        OUT("w %d %a %a %a\n", j, P->lr_wx[j], P->lr_wv[j], P->lr_wa[j]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            OUT("k %d %d %a %a\n", i, j, P->kal_F[i][j], P->kal_Q[i][j]);
    OUT("kfx %d %a %a\n", P->kfx_n, P->kfx_y0_m, P->kfx_dy_m);
    for (int j = 0; j < P->kfx_n; j++)
        OUT("kx %d %a\n", j, P->kfx_N_per_A[j]);
#undef OUT
    assert_true(len < cap);
    return b;
}

static vc_profile *strike_profile(void)
{
    vc_profile *p = NULL;
    vc_error err;
    int n = 1001;
    assert_int_equal(vc_profile_new(n, 0.0, 1e-4, &p, &err), VC_OK);
    for (int k = 0; k < n; k++) {
        double t = p->t_s[k], w = 2 * 3.14159265358979 / 0.1, u = (t - 0.04) / 0.004;
        p->x_m[k] = 2.5e-3 * (1 - cos(w * t));
        p->v_m_per_s[k] = 2.5e-3 * w * sin(w * t);
        p->a_m_per_s2[k] = 2.5e-3 * w * w * cos(w * t);
        p->F_N[k] = 3 + 25 * exp(-u * u);
    }
    return p;
}

/* The header's values are the device's (the FEM's Kf and L, device.h). */
static void ctl_fem(const vc_design *d, const vc_ctl_opts *o, vc_fw_params *fw, vc_tran_params *pl)
{
    vc_error err;
    vc_device *dev = NULL;
    assert_int_equal(vc_device_new(d, NULL, &dev, &err), VC_OK);
    assert_int_equal(vc_ctl_from_device(dev, o, fw, pl, &err), VC_OK);
    vc_device_free(&dev);
}

/* One configuration: header from the CLI, trace from the library, host build. */
static void round_trip(const char *extra_opt, vc_fw_filter filter, int degree, int with_float,
                       const char *kfx_csv)
{
    char header[512], trace[512], host[512], hostf[512], cmd[4096], *out = NULL, *errs = NULL;
    snprintf(header, sizeof header, "%s/actuator_params.h", dir);
    snprintf(trace, sizeof trace, "%s/trace.txt", dir);
    snprintf(host, sizeof host, "%s/fw_host", dir);
    snprintf(hostf, sizeof hostf, "%s/fw_host_float", dir);
    char a0[] = "firmware", a1[] = DESIGN, a2[] = "-o", a4[64];
    snprintf(a4, sizeof a4, "%s", extra_opt ? extra_opt : "");
    char *argv[] = {a0, a1, a2, header, a4, NULL};
    int argc = extra_opt ? 5 : 4;
    assert_int_equal(vc_cli_firmware(argc, argv), 0);

    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load(DESIGN, NULL, 0, &df, &err), VC_OK);
    vc_ctl_opts o;
    vc_ctl_opts_default(&o);
    o.filter = filter;
    o.lr_degree = degree;
    double *ky = NULL, *kk = NULL;
    if (kfx_csv) {
        assert_int_equal(vc_ctl_load_kfx(kfx_csv, &o.kfx_n, &ky, &kk, &err), VC_OK);
        o.kfx_y_m = ky;
        o.kfx_N_per_A = kk;
    }
    vc_fw_params *fw = malloc(sizeof *fw);
    assert_non_null(fw);
    vc_tran_params pl;
    ctl_fem(&df->d, &o, fw, &pl);
    free(ky);
    free(kk);
    if (kfx_csv)
        assert_int_equal(fw->kfx_n, VC_FW_MAX_KFX); /* a non-uniform table is resampled */
    pl.record_trace = 1;
    vc_profile *prof = strike_profile();
    vc_tran_result *r = NULL;
    assert_int_equal(vc_tran_run(&pl, fw, prof, &r, &err), VC_OK);
    assert_true(r->n_events > 1000);
    FILE *fp = fopen(trace, "w");
    assert_non_null(fp);
    assert_int_equal(vc_tran_trace_write(fp, r), VC_OK);
    fclose(fp);

    /* the two builds run side by side (each cc start costs a few tenths of a second) */
    if (with_float)
        snprintf(cmd, sizeof cmd,
                 "cc -std=c11 -O1 -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror "
                 "-I'%s' -Isrc/firmware tests/firmware/fw_host.c src/firmware/vc_fw.c -o '%s' & "
                 "cc -std=c11 -O1 -Wall -Wextra -Wpedantic -Werror -DVC_FW_REAL=float "
                 "-I'%s' -Isrc/firmware tests/firmware/fw_host.c src/firmware/vc_fw.c -o '%s'; "
                 "a=$?; wait $! ; b=$?; [ $a -eq 0 ] && [ $b -eq 0 ] && [ -x '%s' ]",
                 dir, host, dir, hostf, host);
    else
        snprintf(cmd, sizeof cmd,
                 "cc -std=c11 -O1 -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror "
                 "-I'%s' -Isrc/firmware tests/firmware/fw_host.c src/firmware/vc_fw.c -o '%s'",
                 dir, host);
    int rc = vc_test_run(cmd, &out, &errs);
    if (rc != 0)
        print_message("host build failed:\n%s\n", errs ? errs : "");
    assert_int_equal(rc, 0);
    free(out);
    free(errs);

    snprintf(cmd, sizeof cmd, "'%s' --dump", host);
    assert_int_equal(vc_test_run(cmd, &out, &errs), 0);
    char *want = expected_dump(fw);
    assert_string_equal(out, want);
    free(want);
    free(out);
    free(errs);

    snprintf(cmd, sizeof cmd, "'%s' '%s'", host, trace);
    rc = vc_test_run(cmd, &out, &errs);
    print_message("%s filter: host replay (double): %s", filter == VC_FW_FILTER_KALMAN ? "Kalman" : "regression", out);
    assert_int_equal(rc, 0);
    char expect[64];
    snprintf(expect, sizeof expect, "updates %d mismatches 0 max_diff 0", r->n_updates);
    assert_non_null(strstr(out, expect));
    free(out);
    free(errs);

    if (with_float) {
        /* single precision: within 1e-3 of the command (15 mV of 15 V) */
        snprintf(cmd, sizeof cmd, "'%s' '%s' --tolerance 1e-3", hostf, trace);
        rc = vc_test_run(cmd, &out, &errs);
        print_message("host replay (float): %s", out);
        assert_int_equal(rc, 0);
        free(out);
        free(errs);
    }

    vc_tran_result_free(&r);
    vc_profile_free(&prof);
    free(fw);
    vc_design_free(&df);
}

static void test_header_round_trip_regression(void **state)
{
    (void)state;
    round_trip(NULL, VC_FW_FILTER_LR, 2, 1, NULL);
}

static void test_header_round_trip_kalman(void **state)
{
    (void)state;
    round_trip("--filter=kalman", VC_FW_FILTER_KALMAN, 2, 0, NULL);
}

/* A Kf(x) table (non-uniform, so it is resampled onto the firmware's grid) goes
 * through the header bit for bit, and the host build compensates with it exactly as
 * the simulator's loop does; the resampled grid reproduces the table's piecewise-
 * linear curve at every grid point. */
static void test_header_round_trip_kfx(void **state)
{
    (void)state;
    char csv[512], opt[600];
    snprintf(csv, sizeof csv, "%s/kfx.csv", dir);
    FILE *fp = fopen(csv, "w");
    assert_non_null(fp);
    fprintf(fp, "x_m,Kf_N_per_A\n-0.008,20\n-0.002,33\n0,35.2\n0.003,32\n0.008,19\n");
    fclose(fp);
    snprintf(opt, sizeof opt, "--kfx=%s", csv);
    round_trip(opt, VC_FW_FILTER_LR, 2, 0, csv);
    static const double y[5] = {-0.008, -0.002, 0, 0.003, 0.008}, k[5] = {20, 33, 35.2, 32, 19};
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load(DESIGN, NULL, 0, &df, &err), VC_OK);
    vc_ctl_opts o;
    vc_ctl_opts_default(&o);
    o.kfx_n = 5;
    o.kfx_y_m = y;
    o.kfx_N_per_A = k;
    vc_fw_params *fw = malloc(sizeof *fw);
    assert_non_null(fw);
    vc_tran_params pl;
    assert_int_equal(vc_ctl_from_design(&df->d, &o, fw, &pl, &err), VC_OK);
    for (int j = 0; j < fw->kfx_n; j++) {
        double yj = fw->kfx_y0_m + j * fw->kfx_dy_m;
        int s = 0;
        while (s < 3 && y[s + 1] < yj)
            s++;
        double want = k[s] + (k[s + 1] - k[s]) * (yj - y[s]) / (y[s + 1] - y[s]);
        assert_true(fabs(fw->kfx_N_per_A[j] - want) < 1e-12 * want);
    }
    /* a table whose positions do not increase is refused */
    static const double ybad[3] = {0, -1e-3, 1e-3}, kbad[3] = {30, 31, 32};
    o.kfx_n = 3;
    o.kfx_y_m = ybad;
    o.kfx_N_per_A = kbad;
    assert_int_equal(vc_ctl_from_design(&df->d, &o, fw, &pl, &err), VC_ERR_INPUT);
    free(fw);
    vc_design_free(&df);
}

/* Copy header `in` to `out` with the value of `name` moved by one ulp (upward). */
static void mutate_header(const char *in, const char *out, const char *name)
{
    FILE *fi = fopen(in, "r"), *fo = fopen(out, "w");
    assert_non_null(fi);
    assert_non_null(fo);
    char line[1024], def[128];
    snprintf(def, sizeof def, "#define %s ", name);
    int done = 0;
    while (fgets(line, sizeof line, fi)) {
        if (!done && strncmp(line, def, strlen(def)) == 0) {
            double v = strtod(line + strlen(def), NULL);
            fprintf(fo, "#define %s %.17g\n", name, nextafter(v, INFINITY));
            done = 1;
        } else {
            fputs(line, fo);
        }
    }
    fclose(fi);
    fclose(fo);
    assert_true(done);
}

/* End to end through the command line on a shipped profile: `vcoil transient
 * --trace` on the double-blow profile, `vcoil firmware` for the header, the host build
 * replays the trace with every command equal bit for bit. Then the same replay with one
 * coefficient moved by one ulp (R, and separately the ZOH factor E) must disagree on
 * some commands (about half: the others round to the same double), so the comparison
 * sees the last bit of a parameter. */
static void test_host_replays_cli_trace(void **state)
{
    (void)state;
    char hdir[300], mdir[2][300], header[400], trace[400], cmd[4096], *out = NULL, *errs = NULL;
    snprintf(hdir, sizeof hdir, "%s/cli", dir);
    snprintf(header, sizeof header, "%s/actuator_params.h", hdir);
    snprintf(trace, sizeof trace, "%s/db_trace.txt", dir);
    const char *muts[2] = {"VC_FW_R_OHM", "VC_FW_ZOH_E"};
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' '%s/m0' '%s/m1' && %s firmware " DESIGN " -o '%s' && "
             "%s transient " DESIGN " --profile data/profiles/double-blow.csv --trace '%s'",
             hdir, dir, dir, vc_test_vcoil(), header, vc_test_vcoil(), trace);
    int rc = vc_test_run(cmd, &out, &errs);
    if (rc != 0)
        print_message("%s\n", errs ? errs : "");
    assert_int_equal(rc, 0);
    free(out);
    free(errs);
    char hm[2][700];
    for (int m = 0; m < 2; m++) {
        snprintf(mdir[m], sizeof mdir[m], "%s/m%d", dir, m);
        snprintf(hm[m], sizeof hm[m], "%s/actuator_params.h", mdir[m]);
        mutate_header(header, hm[m], muts[m]);
    }
    /* updates in the trace: its U lines */
    FILE *fp = fopen(trace, "r");
    assert_non_null(fp);
    char line[512];
    int n_u = 0;
    while (fgets(line, sizeof line, fp))
        n_u += line[0] == 'U';
    fclose(fp);
    assert_true(n_u >= 500); /* 0.5 s at 1 kHz */
    const char *cc = "cc -std=c11 -O1 -Wall -Wextra -Wpedantic -Werror -Isrc/firmware "
                     "tests/firmware/fw_host.c src/firmware/vc_fw.c";
    snprintf(cmd, sizeof cmd, "%s -I'%s' -o '%s/fw_host' & %s -I'%s' -o '%s/fw_host' & "
             "%s -I'%s' -o '%s/fw_host'; a=$?; wait; [ $a -eq 0 ] && [ -x '%s/fw_host' ] && "
             "[ -x '%s/fw_host' ] && [ -x '%s/fw_host' ]",
             cc, hdir, hdir, cc, mdir[0], mdir[0], cc, mdir[1], mdir[1], hdir, mdir[0], mdir[1]);
    rc = vc_test_run(cmd, &out, &errs);
    if (rc != 0)
        print_message("host build failed:\n%s\n", errs ? errs : "");
    assert_int_equal(rc, 0);
    free(out);
    free(errs);
    snprintf(cmd, sizeof cmd, "'%s/fw_host' '%s'", hdir, trace);
    rc = vc_test_run(cmd, &out, &errs);
    print_message("double-blow via the CLI: host replay %s", out);
    assert_int_equal(rc, 0);
    char expect[64];
    snprintf(expect, sizeof expect, "updates %d mismatches 0 max_diff 0\n", n_u);
    assert_string_equal(out, expect);
    free(out);
    free(errs);
    for (int m = 0; m < 2; m++) {
        snprintf(cmd, sizeof cmd, "'%s/fw_host' '%s'", mdir[m], trace);
        rc = vc_test_run(cmd, &out, &errs);
        print_message("%s + 1 ulp: %s", muts[m], out);
        assert_int_equal(rc, 1);
        long nu = 0, nm = 0;
        assert_int_equal(sscanf(out, "updates %ld mismatches %ld", &nu, &nm), 2);
        assert_int_equal(nu, n_u);
        /* one ulp of R moves the rounded command in about a third of the updates; E's term
         * is smaller (E = exp(-T R / L) = 0.095 with the FEM's L): a few percent. Any
         * mismatch shows the replay sees a parameter's last bit. */
        assert_true(nm >= 5);
        free(out);
        free(errs);
    }
}

/* The header is written atomically and never over the command's input. */
static void test_firmware_refuses_input(void **state)
{
    (void)state;
    char copy[512], cmd[1024];
    snprintf(copy, sizeof copy, "%s/design.ini", dir);
    snprintf(cmd, sizeof cmd, "cp " DESIGN " '%s'", copy);
    assert_int_equal(system(cmd), 0);
    struct stat before, after;
    assert_int_equal(stat(copy, &before), 0);
    char a0[] = "firmware", a2[] = "-o", a1[] = DESIGN;
    char *argv[] = {a0, copy, a2, copy, NULL};
    assert_int_equal(vc_cli_firmware(4, argv), VC_EXIT_INPUT);
    assert_int_equal(stat(copy, &after), 0);
    assert_int_equal((long)before.st_size, (long)after.st_size);
    char *argv2[] = {a0, a1, NULL};
    assert_int_equal(vc_cli_firmware(2, argv2), VC_EXIT_USAGE);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_header_round_trip_regression),
        cmocka_unit_test(test_header_round_trip_kalman),
        cmocka_unit_test(test_header_round_trip_kfx),
        cmocka_unit_test(test_host_replays_cli_trace),
        cmocka_unit_test(test_firmware_refuses_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
