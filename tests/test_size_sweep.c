/* test_size_sweep.c - the library's size --sweep and Pareto front (size/size.h,
 * size_sweep.c): a sweep's row is the sizing of a fresh design with the value given as
 * --set (two routes to one optimum), the front keeps each mass limit and ends at the
 * free optimum, the profiles' weights are read or refused, and the round kind's sweep is
 * refused from the device's table. */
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

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "core/consts.h"
#include "core/csv.h"
#include "size/size.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"
static char profile_path[256];

/* The synthetic strike (vc_test_write_strike). */
static int setup(void **state)
{
    (void)state;
    snprintf(profile_path, sizeof profile_path, "/tmp/vctest_sweep_prof_%ld.csv", (long)getpid());
    return vc_test_write_strike(profile_path);
}

static int teardown(void **state)
{
    (void)state;
    unlink(profile_path);
    return 0;
}

static vc_design_file *load(const char *path, const char *set)
{
    vc_design_file *df = NULL;
    vc_error err;
    const char *sets[1] = {set};
    assert_int_equal(vc_design_load(path, sets, set ? 1 : 0, &df, &err), VC_OK);
    return df;
}

static const vc_size_opts IPOPT = {.optimizer = 1, .field_set = 1, .field = VC_FIELD_ANALYTIC};

/* Each row of the sweep is what vc_size gives a fresh design with that key.width. */
static void test_sweep_rows_are_sizings(void **state)
{
    (void)state;
    vc_design_file *df = load(DESIGN, NULL);
    const char *prof[1] = {profile_path};
    vc_sweep sw = {.key = "key.width", .index = vc_design_find("key", "width"), .from = 0.012,
                   .to = 0.016, .steps = 2, .unit = "mm", .unit_scale = 1e-3};
    sw.name = sw.key + 4;
    vc_size_sweep_result r;
    vc_error err;
    assert_int_equal(vc_size_sweep(df, &IPOPT, prof, 1, &sw, 1, NULL, NULL, &r, &err), VC_OK);
    assert_int_equal(r.n, 2);
    assert_null(r.fem);
    const char *sets[2] = {"key.width=12mm", "key.width=16mm"};
    for (int i = 0; i < 2; i++) {
        const double *q = &r.rows[i * VC_SIZE_SWEEP_COLS];
        assert_true(fabs(q[0] - vc_sweep_value(&sw, i)) < 1e-15);
        vc_design_file *one = load(DESIGN, sets[i]);
        vc_size_result s;
        memset(&s, 0, sizeof s);
        assert_int_equal(vc_size_profiles(&s.ss, one, prof, 1, &err), VC_OK);
        assert_int_equal(vc_size(one, &IPOPT, &s, &err), VC_OK);
        assert_non_null(s.best);
        assert_true(vc_test_reldiff(q[4], s.best->pt.E_total_J) < 1e-9);
        assert_true(vc_test_reldiff(q[1], s.best->pt.h_b_m) < 1e-9);
        assert_true(vc_test_reldiff(q[2], s.best->pt.l_b_m) < 1e-9);
        assert_true(vc_test_reldiff(q[5], s.best->pt.act.mass_kg) < 1e-9);
        vc_size_free(&s);
        vc_design_free(&one);
    }
    /* a wider key gives thicker magnets room: less energy (test_cli_size.c's trend) */
    assert_true(r.rows[VC_SIZE_SWEEP_COLS + 4] < r.rows[4]);
    vc_size_sweep_free(&r);
    vc_design_free(&df);
}

/* Each point keeps its mass limit, the energy falls as the limit rises, and the last
 * limit (the free optimum's mass) gives the free optimum's energy. */
static void test_pareto_front(void **state)
{
    (void)state;
    vc_design_file *df = load(DESIGN, NULL);
    const char *prof[1] = {profile_path};
    vc_size_result s;
    memset(&s, 0, sizeof s);
    vc_error err;
    assert_int_equal(vc_size_profiles(&s.ss, df, prof, 1, &err), VC_OK);
    assert_int_equal(vc_size(df, &IPOPT, &s, &err), VC_OK);
    vc_size_pareto_result pr;
    assert_int_equal(vc_size_pareto(&df->d, &s, 4, NULL, NULL, &pr, &err), VC_OK);
    assert_int_equal(pr.n, 4);
    int nok = 0;
    for (int i = 0; i < pr.n; i++) {
        const vc_size_pareto_point *p = &pr.pt[i];
        if (!p->ok)
            continue;
        nok++;
        assert_true(p->mass_kg <= p->mass_max_kg * (1 + 1e-6));
        if (i > 0 && pr.pt[i - 1].ok)
            assert_true(p->E_j_J <= pr.pt[i - 1].E_j_J * (1 + 1e-9));
    }
    assert_true(nok >= 3);
    const vc_size_pareto_point *last = &pr.pt[pr.n - 1];
    assert_true(last->ok);
    assert_true(fabs(last->mass_max_kg - s.best->pt.act.mass_kg) < 1e-15);
    assert_true(vc_test_reldiff(last->E_j_J, s.best->pt.E_total_J) < 1e-4);
    /* fewer than 2 points is a usage error */
    vc_size_pareto_free(&pr);
    assert_int_equal(vc_size_pareto(&df->d, &s, 1, NULL, NULL, &pr, &err), VC_ERR_USAGE);
    vc_size_pareto_free(&pr);
    vc_size_free(&s);
    vc_design_free(&df);
}

/* optim.weights: read under optim.objective = weighted, refused when it does not parse
 * or has another count than the profiles, naming the design. */
static void test_profile_weights(void **state)
{
    (void)state;
    const char *prof[1] = {profile_path};
    vc_error err;
    vc_design_file *df = load(DESIGN, NULL);
    assert_int_equal(vc_design_set(df, "optim.objective=weighted", 1, &err), VC_OK);
    assert_int_equal(vc_design_set(df, "optim.weights=2.5", 2, &err), VC_OK);
    vc_size_session ss;
    memset(&ss, 0, sizeof ss);
    assert_int_equal(vc_size_profiles(&ss, df, prof, 1, &err), VC_OK);
    assert_int_equal(ss.np, 1);
    assert_true(ss.sp[0].weight == 2.5);
    assert_true(ss.sp[0].n > 1000);
    vc_size_session_free(&ss);
    assert_int_equal(vc_design_set(df, "optim.weights=1,2", 3, &err), VC_OK);
    assert_int_equal(vc_size_profiles(&ss, df, prof, 1, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "2 values for 1 profiles"));
    assert_int_equal(vc_design_set(df, "optim.weights=x", 4, &err), VC_OK);
    assert_int_equal(vc_size_profiles(&ss, df, prof, 1, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "'x'"));
    assert_int_equal(ss.np, 0);
    vc_design_free(&df);
}

/* The round kind's sweep is refused from the device's table, before any sizing. */
static void test_round_sweep_refused(void **state)
{
    (void)state;
    vc_design_file *df = load("data/designs/round_vca.ini", NULL);
    const char *prof[1] = {profile_path};
    vc_sweep sw = {.key = "key.width", .index = vc_design_find("key", "width"), .from = 0.012,
                   .to = 0.016, .steps = 2, .unit = "mm", .unit_scale = 1e-3};
    vc_size_sweep_result r;
    vc_error err;
    assert_int_equal(vc_size_sweep(df, &IPOPT, prof, 1, &sw, 1, NULL, NULL, &r, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "round"));
    assert_int_equal(r.n, 0);
    vc_size_sweep_free(&r);
    vc_design_free(&df);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sweep_rows_are_sizings),
        cmocka_unit_test(test_pareto_front),
        cmocka_unit_test(test_profile_weights),
        cmocka_unit_test(test_round_sweep_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
