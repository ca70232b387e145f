/* test_tran_out.c - a transient run's files and timing (transient.h: vc_tran_write_csv,
 * vc_tran_trace_file, vc_tran_time_loop) and the profiles' travel of the L(x, i)
 * planning (control.h: vc_ctl_profiles_travel), called directly: the CSV read back
 * equals the result bit for bit (%.17g) and its voltage terms add up to eq. 4, the trace
 * holds one update line per loop update and is not written over a file just read, the timing's order (raw worst >= worst >= mean
 * > 0), a trace into a missing folder refused, and the travel as y = -x. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "control/control.h"
#include "core/consts.h"
#include "core/csv.h"
#include "transient/transient.h"
#include "tran_testutil.h"

static vc_profile *wavy_profile(void)
{
    int n = 1001;
    vc_profile *p = NULL;
    vc_error err;
    assert_int_equal(vc_profile_new(n, 0.0, 1e-4, &p, &err), VC_OK);
    for (int k = 0; k < n; k++) {
        double t = p->t_s[k], w = 2 * VC_PI / 0.1;
        p->x_m[k] = 2e-3 * (1 - cos(w * t));
        p->v_m_per_s[k] = 2e-3 * w * sin(w * t);
        p->a_m_per_s2[k] = 2e-3 * w * w * cos(w * t);
        p->F_N[k] = 5.0 + 4.0 * sin(2 * VC_PI * 20 * t);
    }
    return p;
}

/* The shared plant and controller (tran_testutil.h: R 10 ohm, L 10 mH, Kf 35 N/A, 50 g on
 * both sides, noiseless sensors), no delay, the trace recorded. */
static void plant(vc_tran_params *p, vc_fw_params *fw)
{
    vc_test_tran_perfect(p, fw);
    p->record_trace = 1;
}

static void test_csv_trace_timing(void **state)
{
    (void)state;
    vc_profile *prof = wavy_profile();
    vc_tran_params p;
    vc_fw_params fw;
    plant(&p, &fw);
    vc_tran_result *r = NULL;
    vc_error err;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    assert_true(r->n > 100 && r->n_updates > 10 && r->n_events > r->n_updates);

    char csv[] = "/tmp/vc_tran_outXXXXXX";
    int fd = mkstemp(csv);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(vc_tran_write_csv(csv, r, &err), VC_OK);
    vc_csv *c = NULL;
    assert_int_equal(vc_csv_read(csv, &c, &err), VC_OK);
    assert_int_equal(c->n_rows, r->n);
    int ci = vc_csv_col(c, "i_A"), ce = vc_csv_col(c, "F_error_N"), cv = vc_csv_col(c, "V_V");
    int cr = vc_csv_col(c, "V_R_V"), cl = vc_csv_col(c, "V_L_V"), cm = vc_csv_col(c, "V_emf_V");
    assert_true(ci >= 0 && ce >= 0 && cv >= 0 && cr >= 0 && cl >= 0 && cm >= 0);
    double vmax = 0;
    for (int k = 0; k < r->n; k++)
        vmax = fmax(vmax, fabs(r->V_V[k]));
    for (int k = 0; k < r->n; k++) {
        assert_true(vc_csv_at(c, k, ci) == r->i_A[k]); /* %.17g round trip */
        assert_true(vc_csv_at(c, k, ce) == r->F_del_N[k] - r->F_target_N[k]);
        /* eq. 4 on the step means: V = R i + L di/dt + Kf v */
        double sum = vc_csv_at(c, k, cr) + vc_csv_at(c, k, cl) + vc_csv_at(c, k, cm);
        assert_true(fabs(vc_csv_at(c, k, cv) - sum) <= 1e-9 * fmax(vmax, 1.0));
    }
    vc_csv_free(&c);

    /* the CSV was read: the output guard refuses to write over it (core/fileio.h) */
    assert_int_equal(vc_tran_trace_file(csv, r, "test design", &err), VC_ERR_INPUT);
    unlink(csv);
    char tr[] = "/tmp/vc_tran_traceXXXXXX";
    fd = mkstemp(tr);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(vc_tran_trace_file(tr, r, "test design", &err), VC_OK);
    FILE *fp = fopen(tr, "r");
    assert_non_null(fp);
    char line[512];
    int nu = 0;
    while (fgets(line, sizeof line, fp))
        nu += line[0] == 'U' && line[1] == ' ';
    fclose(fp);
    assert_int_equal(nu, r->n_updates);
    unlink(tr);
    assert_int_equal(vc_tran_trace_file("/nonexistent/dir/trace.txt", r, "d", &err), VC_ERR_IO);
    assert_int_equal(access("/nonexistent/dir/trace.txt", F_OK), -1);

    vc_fw_params fw2 = fw;
    vc_tran_timing tm;
    vc_tran_time_loop(&fw2, r, 3, &tm);
    assert_true(tm.mean_s > 0.0);
    assert_true(tm.worst_s >= tm.mean_s);
    assert_true(tm.worst_raw_s >= tm.worst_s);
    assert_true(tm.sample_mean_s >= 0.0);
    vc_tran_result_free(&r);
    vc_profile_free(&prof);
}

static void test_profiles_travel(void **state)
{
    (void)state;
    vc_error err;
    vc_profile *a = NULL, *b = NULL;
    assert_int_equal(vc_profile_new(3, 0.0, 1e-3, &a, &err), VC_OK);
    assert_int_equal(vc_profile_new(2, 0.0, 1e-3, &b, &err), VC_OK);
    a->x_m[0] = 0.0;
    a->x_m[1] = 5e-3;
    a->x_m[2] = 1e-3;
    b->x_m[0] = -1e-3;
    b->x_m[1] = 2e-3;
    const vc_profile *pr[2] = {a, b};
    double lo, hi;
    vc_ctl_profiles_travel(pr, 2, &lo, &hi);
    assert_true(lo == -5e-3 && hi == 1e-3); /* y = -x */
    vc_ctl_profiles_travel(pr, 1, &lo, &hi);
    assert_true(lo == -5e-3 && hi == 0.0 && !signbit(hi)); /* the rest sample reads +0 */
    vc_ctl_profiles_travel(pr, 0, &lo, &hi);
    assert_true(lo == 0.0 && hi == 0.0);
    vc_profile_free(&a);
    vc_profile_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_trace_timing),
        cmocka_unit_test(test_profiles_travel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
