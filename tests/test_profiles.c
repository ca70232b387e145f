/* test_profiles.c - profile loader (rejections with file and line), resampling,
 * derived kinematics, summary figures and the F_act^2 integral of eq. (8). */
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
#include <unistd.h>

#include "profiles/profiles.h"

/* text buffer for a CSV built on the fly */
static char *csv_rows(const char *header, int n, double dt, int bad_row, const char *bad)
{
    size_t cap = 64 + (size_t)n * 128;
    char *s = malloc(cap);
    assert_non_null(s);
    size_t len = (size_t)snprintf(s, cap, "# test profile\n%s\n", header);
    for (int i = 0; i < n; i++) {
        double t = i * dt;
        if (i == bad_row)
            len += (size_t)snprintf(s + len, cap - len, "%s\n", bad);
        else
            len += (size_t)snprintf(s + len, cap - len, "%.17g,%.17g,%.17g\n", t, 0.001 * t,
                                    2.0 + t);
    }
    return s;
}

static void expect_reject(const char *text, int line, const char *what)
{
    vc_profile *p = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_profile_parse(text, "p.csv", NULL, &p, &err);
    assert_int_equal(st, VC_ERR_INPUT);
    assert_null(p);
    if (line >= 0)
        assert_int_equal(err.line, line);
    assert_string_equal(err.file, "p.csv");
    if (what && !strstr(err.msg, what)) {
        print_message("message '%s' lacks '%s'\n", err.msg, what);
        fail();
    }
}

/* docs/architecture.md's list: empty files, missing columns, non-numbers, NaN/Inf, non-increasing
 * time (equal and decreasing), too few rows; each message names the file, the line
 * and the column. */
static void test_loader_rejects(void **state)
{
    (void)state;
    char *s;
    expect_reject("", -1, "empty");
    expect_reject("# only a comment\n", -1, NULL);
    expect_reject("t_s,x_m,F_N\n", -1, NULL);
    s = csv_rows("t_s,x_m", 20, 1e-3, -1, NULL);
    /* rows have 3 fields but the header 2: the CSV layer rejects the field count */
    expect_reject(s, -1, NULL);
    free(s);
    s = csv_rows("t_s,x_m,G_N", 20, 1e-3, -1, NULL);
    expect_reject(s, 2, "F_N");
    free(s);
    s = csv_rows("t_s,x_m,F_N", 20, 1e-3, 5, "0.005,nan,2");
    expect_reject(s, 8, "x_m");
    free(s);
    s = csv_rows("t_s,x_m,F_N", 20, 1e-3, 5, "0.005,0.1,inf");
    expect_reject(s, 8, "F_N");
    free(s);
    s = csv_rows("t_s,x_m,F_N", 20, 1e-3, 5, "0.004,0.1,1");
    expect_reject(s, 8, "t_s");
    free(s);
    s = csv_rows("t_s,x_m,F_N", 20, 1e-3, 5, "0.0035,0.1,1");
    expect_reject(s, 8, "t_s");
    free(s);
    s = csv_rows("t_s,x_m,F_N", 3, 1e-3, -1, NULL);
    expect_reject(s, -1, "rows");
    free(s);
    s = csv_rows("t_s,x_m,F_N", 20, 1e-3, 7, "0.007,abc,1");
    expect_reject(s, 10, "x_m");
    free(s);
    vc_profile *p = NULL;
    vc_error err;
    assert_int_equal(vc_profile_load("/nonexistent/p.csv", NULL, &p, &err), VC_ERR_IO);
}

/* Uniform input with v and a given is kept as is; columns may come in any order. */
static void test_loader_keeps_uniform(void **state)
{
    (void)state;
    char buf[4096];
    size_t len = (size_t)snprintf(buf, sizeof buf, "F_N,a_m_per_s2,t_s,v_m_per_s,x_m\n");
    for (int i = 0; i < 20; i++)
        len += (size_t)snprintf(buf + len, sizeof buf - len, "%d,%d,%.17g,%d,%d\n", i, -i,
                                i * 0.001, 2 * i, 3 * i);
    vc_profile *p = NULL;
    vc_error err;
    assert_int_equal(vc_profile_parse(buf, "u.csv", NULL, &p, &err), VC_OK);
    assert_int_equal(p->n, 20);
    assert_false(p->resampled);
    assert_false(p->derived_v);
    for (int i = 0; i < 20; i++) {
        assert_true(p->F_N[i] == i);
        assert_true(p->a_m_per_s2[i] == -i);
        assert_true(p->v_m_per_s[i] == 2 * i);
        assert_true(p->x_m[i] == 3 * i);
    }
    assert_true(fabs(p->dt_s - 0.001) < 1e-15);
    vc_profile_free(&p);
    vc_profile_free(&p);
}

/* Non-uniform samples of a smooth function land on the requested step. Steffen's
 * cubic is third order away from extrema but clips its slopes at extrema (that is
 * what keeps it monotone), so the error there is second order: measured 5.7e-5 on
 * sin(2 pi 5 t) sampled every 1 ms +-30 %; 2e-4 allowed. The derived velocity of a
 * resampled parabola is checked to 2e-5 m/s (1 % of its smallest value). */
static void test_resample_known_function(void **state)
{
    (void)state;
    enum { N = 301 };
    double t[N], x[N], F[N];
    for (int i = 0; i < N; i++) {
        /* deterministic jitter of +-30 % of the 1 ms step */
        double j = 0.3 * sin(12.9898 * i);
        t[i] = (i + (i > 0 && i < N - 1 ? j : 0.0)) * 1e-3;
    }
    for (int i = 0; i < N; i++) {
        x[i] = 0.01 * t[i] * t[i] + 0.002 * t[i];
        F[i] = sin(2.0 * 3.14159265358979323846 * 5.0 * t[i]);
    }
    vc_profile_opts o;
    vc_profile_opts_default(&o);
    o.dt_s = 5e-4;
    vc_profile *p = NULL;
    vc_error err;
    assert_int_equal(vc_profile_from_samples(t, x, NULL, NULL, F, N, &o, "nu", NULL, &p, &err),
                     VC_OK);
    assert_true(p->resampled);
    assert_int_equal(p->n, 601);
    double emax = 0.0;
    for (int i = 0; i < p->n; i++) {
        double tt = p->t_s[i];
        double e = fabs(p->F_N[i] - sin(2.0 * 3.14159265358979323846 * 5.0 * tt));
        if (e > emax)
            emax = e;
    }
    print_message("# Steffen resampling max error %.3g\n", emax);
    assert_true(emax < 2e-4);
    /* the parabola x(t): resampled with small error, v and a derived from it */
    for (int i = 10; i < p->n - 10; i++) {
        double tt = p->t_s[i];
        assert_true(fabs(p->v_m_per_s[i] - (0.02 * tt + 0.002)) < 2e-5);
    }
    vc_profile_free(&p);

    /* monotone data stay monotone (no overshoot at a step) */
    for (int i = 0; i < N; i++)
        F[i] = t[i] < 0.15 ? 0.0 : 10.0;
    assert_int_equal(vc_profile_from_samples(t, x, NULL, NULL, F, N, &o, "nu", NULL, &p, &err),
                     VC_OK);
    for (int i = 0; i < p->n; i++)
        assert_true(p->F_N[i] >= 0.0 && p->F_N[i] <= 10.0);
    vc_profile_free(&p);
}

/* Missing v, a on a uniform parabola: the centred parabola fit is exact. */
static void test_derived_exact(void **state)
{
    (void)state;
    enum { N = 200 };
    double t[N], x[N], F[N];
    for (int i = 0; i < N; i++) {
        t[i] = i * 1e-4;
        x[i] = 0.004 + 0.3 * t[i] - 10.0 * t[i] * t[i];
        F[i] = 1.0;
    }
    vc_profile *p = NULL;
    assert_int_equal(vc_profile_from_samples(t, x, NULL, NULL, F, N, NULL, "d", NULL, &p, NULL),
                     VC_OK);
    assert_true(p->derived_v && p->derived_a);
    assert_false(p->resampled);
    for (int i = 0; i < N; i++) {
        assert_true(fabs(p->v_m_per_s[i] - (0.3 - 20.0 * t[i])) < 1e-9);
        assert_true(fabs(p->a_m_per_s2[i] + 20.0) < 1e-6);
    }
    vc_profile_free(&p);
}

/* F = c t, a = a0 on [0, T]: integral of (F - m (a0 + g))^2 is
 * c^2 T^3 / 3 - c m (a0 + g) T^2 + m^2 (a0 + g)^2 T; the trapezoid error is
 * c^2 T h^2 / 6, 1e-9 relative here. Plus the other summary figures. */
static void test_summary_analytic(void **state)
{
    (void)state;
    const double T = 0.2, h = 1e-5, c = 150.0, a0 = 3.0, m = 0.07, g = VC_GRAVITY_M_PER_S2;
    int n = (int)lround(T / h) + 1;
    vc_profile *p = NULL;
    assert_int_equal(vc_profile_new(n, 0.0, h, &p, NULL), VC_OK);
    for (int i = 0; i < n; i++) {
        double t = p->t_s[i];
        p->F_N[i] = c * t;
        p->a_m_per_s2[i] = a0;
        p->v_m_per_s[i] = a0 * t;
        p->x_m[i] = 0.5 * a0 * t * t;
    }
    vc_profile_summary s;
    vc_profile_summarize(p, m, g, &s);
    double k = m * (a0 + g);
    double exact = c * c * T * T * T / 3.0 - c * k * T * T + k * k * T;
    assert_true(fabs(s.F_act_sq_integral_N2s / exact - 1.0) < 1e-8);
    assert_true(fabs(s.duration_s - T) < 1e-12);
    assert_true(fabs(s.sample_rate_Hz - 1e5) < 1e-6);
    assert_true(fabs(s.F_peak_N - c * T) < 1e-9);
    assert_true(fabs(s.dFdt_peak_N_per_s - c) < 1e-6);
    assert_true(fabs(s.stroke_m - 0.5 * a0 * T * T) < 1e-12);
    assert_true(fabs(s.v_peak_m_per_s - a0 * T) < 1e-12);
    assert_true(fabs(s.a_peak_m_per_s2 - a0) < 1e-12);
    assert_true(fabs(s.F_rms_N - c * T / sqrt(3.0)) < 1e-6);
    vc_profile_free(&p);
}

/* write + load returns the same numbers bit for bit (%.17g). */
static void test_roundtrip(void **state)
{
    (void)state;
    vc_profile *p = NULL, *q = NULL;
    vc_error err;
    assert_int_equal(vc_profile_new(50, 0.0, 1.0 / 3000.0, &p, NULL), VC_OK);
    for (int i = 0; i < 50; i++) {
        p->x_m[i] = sin(i * 0.1) / 3.0;
        p->v_m_per_s[i] = cos(i * 0.1) / 7.0;
        p->a_m_per_s2[i] = -i / 9.0;
        p->F_N[i] = exp(i * 0.01) / 11.0;
    }
    char path[] = "/tmp/vc_prof_rtXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(vc_profile_write(p, path, "round trip", &err), VC_OK);
    assert_int_equal(vc_profile_load(path, NULL, &q, &err), VC_OK);
    assert_int_equal(q->n, 50);
    for (int i = 0; i < 50; i++) {
        assert_true(q->t_s[i] == p->t_s[i]);
        assert_true(q->x_m[i] == p->x_m[i]);
        assert_true(q->v_m_per_s[i] == p->v_m_per_s[i]);
        assert_true(q->a_m_per_s2[i] == p->a_m_per_s2[i]);
        assert_true(q->F_N[i] == p->F_N[i]);
    }
    unlink(path);
    vc_profile_free(&p);
    vc_profile_free(&q);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loader_rejects),
        cmocka_unit_test(test_loader_keeps_uniform),
        cmocka_unit_test(test_resample_known_function),
        cmocka_unit_test(test_derived_exact),
        cmocka_unit_test(test_summary_analytic),
        cmocka_unit_test(test_roundtrip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
