/* test_fit.c - bench fits: recovery of known parameters, interval coverage over seeded
 * repetitions, outliers, bad records, Kf(x), Hall calibration, write-back, and the
 * `vcoil fit` command (called in-process: this file compiles cmd_fit.c itself). */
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
#include "core/design.h"
#include "control/control.h"
#include "core/fileio.h"
#include "core/guard.h"
#include "fit/fit.h"
#include "profiles/lrfilter.h"
#include "testutil.h"

/* The generator of the sample records, and the command under test. */
#include "tests/tools/gen_bench.c"

/* PLplot's cairo driver leaves fontconfig's caches allocated at exit (not ours, not a
 * growing leak): keep them out of the AddressSanitizer build's leak report. */
#ifdef __SANITIZE_ADDRESS__
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libfontconfig\nleak:libcairo\nleak:libpango\n";
}
#endif

/* ---- helpers ---- */

/* Columns of a generated record; a T_degC column becomes the temperature (kelvin,
 * into tk, at least r->n values). */
static vc_fit_data data_of(const gb_record *r, double *tk)
{
    vc_fit_data d;
    memset(&d, 0, sizeof d);
    d.file = "synthetic";
    d.header_line = 1;
    d.n = r->n;
    d.stride = r->ncol;
    for (int k = 0; k < r->ncol && k < 4; k++) {
        if (strcmp(r->names[k], "T_degC") == 0 && tk) {
            for (int j = 0; j < r->n; j++)
                tk[j] = r->d[(long)j * r->ncol + k] + 273.15;
            d.temp = tk;
        } else {
            d.col[k] = r->d + k;
        }
    }
    return d;
}

static vc_fit_result *fit_rec(vc_fit_kind k, const gb_record *rec, const vc_fit_options *o)
{
    double *tk = malloc(sizeof(double) * (size_t)rec->n);
    vc_fit_data d = data_of(rec, tk);
    vc_fit_result *r = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_status s = vc_fit_run(k, &d, o, &r, &err);
    free(tk);
    if (s != VC_OK)
        fail_msg("fit %s failed: %s", vc_fit_kind_str(k), err.msg);
    return r;
}

static vc_fit_result *fit_file(vc_fit_kind k, const char *path, const vc_fit_options *o)
{
    vc_csv *c = NULL;
    vc_error err;
    vc_error_clear(&err);
    double *tb = NULL;
    vc_fit_data d;
    vc_fit_result *r = NULL;
    if (vc_csv_read(path, &c, &err) != VC_OK || vc_fit_data_from_csv(k, c, &d, &tb, &err) != VC_OK ||
        vc_fit_run(k, &d, o, &r, &err) != VC_OK)
        fail_msg("%s: %s", path, err.msg);
    free(tb);
    vc_csv_free(&c);
    return r;
}

static int covers(const vc_fit_result *r, const char *name, double truth)
{
    const vc_fit_param *p = vc_fit_param_get(r, name);
    if (!p)
        fail_msg("no parameter %s", name);
    return p->lo <= truth && truth <= p->hi;
}

static void assert_covers(const vc_fit_result *r, const char *name, double truth)
{
    const vc_fit_param *p = vc_fit_param_get(r, name);
    assert_non_null(p);
    if (!(p->lo <= truth && truth <= p->hi))
        fail_msg("%s %s = %.9g, interval [%.9g, %.9g] misses the truth %.9g",
                 vc_fit_kind_str(r->kind), name, p->value, p->lo, p->hi, truth);
}

/* Run `vcoil fit ARGS...` (the binary); stdout and stderr captured (caller frees). */
static int run_fit(char **out, char **errs, ...)
{
    const char *argv[32];
    int argc = 0;
    argv[argc++] = "fit";
    va_list ap;
    va_start(ap, errs);
    const char *a;
    while ((a = va_arg(ap, const char *)) != NULL && argc < 32)
        argv[argc++] = a;
    va_end(ap);
    return vc_test_vcoil_argv(argc, argv, out, errs);
}

static double jnum(const cJSON *j, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, key);
    if (!cJSON_IsNumber(v))
        fail_msg("JSON key %s missing or not a number", key);
    return v->valuedouble;
}

/* ---- the sample records ---- */

/* data/bench/ holds exactly the bytes the seeded generator writes. */
static void test_samples_match_generator(void **state)
{
    (void)state;
    char dir[] = "/tmp/vcfit_benchXXXXXX";
    assert_non_null(mkdtemp(dir));
    for (int k = 0; k < GB_N_SAMPLES; k++) {
        gb_record r = {0};
        const char *name = NULL, *comment = NULL;
        assert_int_equal(gb_sample(k, &r, &name, &comment), 0);
        assert_int_equal(gb_write(dir, name, comment, &r), 0);
        gb_free(&r);
        char path[256], fresh[300];
        snprintf(path, sizeof path, "data/bench/%s", name);
        snprintf(fresh, sizeof fresh, "%s/%s", dir, name);
        char *a = NULL, *b = NULL;
        size_t na = 0, nb = 0;
        vc_error err;
        if (vc_file_read_all(path, &a, &na, &err) != VC_OK)
            fail_msg("%s: %s (regenerate with tests/tools/gen_bench.c)", path, err.msg);
        assert_int_equal(vc_file_read_all(fresh, &b, &nb, &err), VC_OK);
        if (na != nb || memcmp(a, b, na) != 0) {
            size_t i = 0;
            int line = 1;
            while (i < na && i < nb && a[i] == b[i])
                line += a[i++] == '\n';
            fail_msg("%s differs from the generator's output from line %d (regenerate with "
                     "tests/tools/gen_bench.c)",
                     path, line);
        }
        free(a);
        free(b);
        unlink(fresh);
    }
    rmdir(dir);
}

/* Every sample record's fit covers the truth it was made from. */
static void test_recover_samples(void **state)
{
    (void)state;
    vc_fit_options o;
    vc_fit_options_default(&o);
    const gb_truth *t = &GB_PAPER;
    vc_fit_result *r = fit_file(VC_FIT_KF, "data/bench/kf.csv", &o);
    assert_covers(r, "Kf", t->kf_N_per_A);
    assert_covers(r, "F0", t->f0_N);
    assert_int_equal(r->n_outliers, 2);
    assert_int_equal(r->outlier_line[0], 2 + 1 + 1 + 31 / 3); /* 2 comments, header, row 10 */
    assert_int_equal(r->n_points, 29);
    vc_fit_result_free(&r);

    r = fit_file(VC_FIT_R, "data/bench/r.csv", &o);
    assert_covers(r, "R_20degC", t->r_ohm);
    assert_covers(r, "V0", t->v0_V);
    assert_true(r->r.have_temp);
    vc_fit_result_free(&r);

    r = fit_file(VC_FIT_L, "data/bench/l_step.csv", &o);
    assert_covers(r, "L", t->l_H);
    assert_covers(r, "R", t->r_ohm);
    assert_covers(r, "t0", -0.3e-5);
    vc_fit_result_free(&r);

    r = fit_file(VC_FIT_DYNAMIC, "data/bench/dynamic.csv", &o);
    assert_covers(r, "R", t->r_ohm);
    assert_covers(r, "L", t->l_H);
    assert_covers(r, "Kf", t->kf_N_per_A);
    assert_false(r->dyn.ill_conditioned);
    /* the noise estimates find the generator's 0.5 mA and 1 um within 10 % */
    assert_true(fabs(r->dyn.sigma_i_A / 0.5e-3 - 1.0) < 0.1);
    assert_true(fabs(r->dyn.sigma_x_m / 1e-6 - 1.0) < 0.1);
    vc_fit_result_free(&r);

    r = fit_file(VC_FIT_KFX, "data/bench/kfx.csv", &o);
    double kmax = gb_kfx_truth(t, 0.3e-3);
    /* this record is one of the 1 in 20 whose centre interval misses (BIC chose order
     * 6 here): within 3 standard errors; test_coverage_kfx checks the rate */
    const vc_fit_param *pc = vc_fit_param_get(r, "Kf_center");
    assert_true(fabs(pc->value - kmax) < 3.0 * pc->se);
    assert_covers(r, "loss_x_min", 1.0 - gb_kfx_truth(t, -6e-3) / kmax);
    assert_covers(r, "loss_x_max", 1.0 - gb_kfx_truth(t, 6e-3) / kmax);
    assert_int_equal(r->n_outliers, 2);
    assert_true(fabs(r->kfx.x_center - 0.3e-3) < 0.3e-3);
    /* about 6 % at the stroke ends, as the paper measured */
    assert_true(vc_fit_param_get(r, "loss_x_min")->value > 0.04);
    assert_true(vc_fit_param_get(r, "loss_x_max")->value < 0.08);
    assert_false(r->kfx.limit_lo_found || r->kfx.limit_hi_found); /* 82 %: beyond the data */
    vc_fit_result_free(&r);
}

/* ---- interval coverage ---- */

/* 400 repetitions; 100 under valgrind (VC_TEST_LIGHT, set by tests/run.sh), where the
 * point is memory errors, with the band widened by the larger binomial spread. */
static int n_reps(void)
{
    return getenv("VC_TEST_LIGHT") ? 100 : 400;
}
#define REPS n_reps()

/* Band around 0.95: 400 Bernoulli(0.95) trials have sd 0.011, so +-0.03 is about
 * 2.7 sd ([0.92, 0.98]); the half-width scales as 1/sqrt(reps). extra_lo widens the
 * lower side (post-selection, kfx). */
static void check_band(const char *what, int hits, int reps, double extra_lo)
{
    double rate = (double)hits / reps, w = 0.03 * sqrt(400.0 / reps);
    printf("# coverage %-16s %.3f of %d\n", what, rate, reps);
    if (rate < 0.95 - w - extra_lo || rate > 0.95 + w)
        fail_msg("%s: 95 %% intervals covered the truth in %.3f of %d repetitions", what, rate,
                 reps);
}

static void check_rate(const char *what, int hits, int reps)
{
    check_band(what, hits, reps, 0.0);
}

static void test_coverage_kf_r(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 42);
    vc_fit_options o;
    vc_fit_options_default(&o);
    const gb_truth *t = &GB_PAPER;
    int kf = 0, f0 = 0, rr = 0, v0 = 0;
    for (int rep = 0; rep < REPS; rep++) {
        gb_record rec = {0};
        gb_kf(g, t, 15, 0.15, 0, &rec);
        vc_fit_result *r = fit_rec(VC_FIT_KF, &rec, &o);
        kf += covers(r, "Kf", t->kf_N_per_A);
        f0 += covers(r, "F0", t->f0_N);
        vc_fit_result_free(&r);
        gb_free(&rec);
        gb_r(g, t, 10, 5e-3, rep % 2, &rec);
        r = fit_rec(VC_FIT_R, &rec, &o);
        rr += covers(r, rep % 2 ? "R_20degC" : "R", t->r_ohm);
        v0 += covers(r, "V0", t->v0_V);
        vc_fit_result_free(&r);
        gb_free(&rec);
    }
    check_rate("kf Kf", kf, REPS);
    check_rate("kf F0", f0, REPS);
    check_rate("r R", rr, REPS);
    check_rate("r V0", v0, REPS);
    gsl_rng_free(g);
}

static void test_coverage_l(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 43);
    vc_fit_options o;
    vc_fit_options_default(&o);
    const gb_truth *t = &GB_PAPER;
    int l = 0, rr = 0;
    for (int rep = 0; rep < REPS; rep++) {
        gb_record rec = {0};
        gb_l(g, t, 600, 5e-3, 0.5e-3, &rec);
        vc_fit_result *r = fit_rec(VC_FIT_L, &rec, &o);
        l += covers(r, "L", t->l_H);
        rr += covers(r, "R", t->r_ohm);
        vc_fit_result_free(&r);
        gb_free(&rec);
    }
    check_rate("l L", l, REPS);
    check_rate("l R", rr, REPS);
    gsl_rng_free(g);
}

/* The dynamic fit's intervals (corrected least squares, sensor-noise covariance), at the
 * sample record's noise and at the design's Hall noise of 10 um (23 kHz). */
static void test_coverage_dynamic(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 44);
    vc_fit_options o;
    vc_fit_options_default(&o);
    const gb_truth *t = &GB_PAPER;
    int hit[3] = {0};
    static const char *const names[3] = {"R", "L", "Kf"};
    const double truth[3] = {t->r_ohm, t->l_H, t->kf_N_per_A};
    for (int rep = 0; rep < REPS; rep++) {
        gb_record rec = {0};
        if (rep % 2)
            gb_dynamic(g, t, 2000, 1e4, 10e-3, 0.5e-3, 1e-6, 0, &rec);
        else
            gb_dynamic(g, t, 4600, 23e3, 10e-3, 1e-3, 10e-6, 0, &rec);
        vc_fit_result *r = fit_rec(VC_FIT_DYNAMIC, &rec, &o);
        for (int k = 0; k < 3; k++)
            hit[k] += covers(r, names[k], truth[k]);
        vc_fit_result_free(&r);
        gb_free(&rec);
    }
    check_rate("dynamic R", hit[0], REPS);
    check_rate("dynamic L", hit[1], REPS);
    check_rate("dynamic Kf", hit[2], REPS);
    gsl_rng_free(g);
}

/* Kf(x): the intervals after the BIC order choice. Choosing the order from the same
 * data makes them slightly optimistic (post-selection), so the band is [0.90, 0.98]. */
static void test_coverage_kfx(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 45);
    vc_fit_options o;
    vc_fit_options_default(&o);
    const gb_truth *t = &GB_PAPER;
    double kmax = gb_kfx_truth(t, 0.3e-3);
    double lo = 1.0 - gb_kfx_truth(t, -6e-3) / kmax, hi = 1.0 - gb_kfx_truth(t, 6e-3) / kmax;
    int h[3] = {0};
    for (int rep = 0; rep < REPS; rep++) {
        gb_record rec = {0};
        gb_kfx(g, t, 49, 0.03, 0, &rec);
        vc_fit_result *r = fit_rec(VC_FIT_KFX, &rec, &o);
        h[0] += covers(r, "Kf_center", kmax);
        h[1] += covers(r, "loss_x_min", lo);
        h[2] += covers(r, "loss_x_max", hi);
        vc_fit_result_free(&r);
        gb_free(&rec);
    }
    static const char *const what[3] = {"kfx Kf_center", "kfx loss_x_min", "kfx loss_x_max"};
    for (int k = 0; k < 3; k++)
        check_band(what[k], h[k], REPS, 0.02 * sqrt(400.0 / REPS));
    gsl_rng_free(g);
}

/* Hall: with an ideal linear pair eq. 2 holds exactly, so k and x0 have a truth
 * (gb_hall_linear); the sensor noise enters the regressor s, whose attenuation bias
 * here is 2e-5 of k against a standard error of 4e-4 (negligible). */
static void test_coverage_hall(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 46);
    vc_fit_options o;
    vc_fit_options_default(&o);
    int hk = 0, hx = 0;
    for (int rep = 0; rep < REPS; rep++) {
        gb_record rec = {0};
        gb_hall_linear(g, 121, 0.2e-3, 2e-3, 5e-6, &rec);
        vc_fit_result *r = fit_rec(VC_FIT_HALL, &rec, &o);
        hk += covers(r, "k", GB_HALL_K);
        hx += covers(r, "x0", 0.2e-3);
        vc_fit_result_free(&r);
        gb_free(&rec);
    }
    check_rate("hall k", hk, REPS);
    check_rate("hall x0", hx, REPS);
    gsl_rng_free(g);
}

/* fit compare: Kf from force and from back-EMF are the same constant, so the interval
 * of their difference covers 0 (and the two agree) in about 95 % of repetitions. */
static void test_coverage_compare(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 47);
    vc_fit_options o;
    vc_fit_options_default(&o);
    int hit = 0, agree = 0;
    for (int rep = 0; rep < REPS; rep++) {
        gb_record rk = {0}, rd = {0};
        gb_kf(g, &GB_PAPER, 31, 0.15, 1, &rk);
        gb_dynamic(g, &GB_PAPER, 2000, 1e4, 10e-3, 0.5e-3, 1e-6, 0, &rd);
        vc_fit_result *a = fit_rec(VC_FIT_KF, &rk, &o), *b = fit_rec(VC_FIT_DYNAMIC, &rd, &o);
        vc_fit_comparison c;
        vc_fit_compare(vc_fit_param_get(a, "Kf"), vc_fit_param_get(b, "Kf"), 0.95, &c);
        hit += c.lo <= 0.0 && 0.0 <= c.hi;
        agree += c.agree;
        vc_fit_result_free(&a);
        vc_fit_result_free(&b);
        gb_free(&rk);
        gb_free(&rd);
    }
    check_rate("compare diff", hit, REPS);
    /* the test and the interval are the same statement */
    assert_int_equal(agree, hit);
    gsl_rng_free(g);
}

/* ---- outliers ---- */

/* A 20-point record with one glitch loses exactly the glitch, with its residual and
 * its score above the stated limit; clean 20-point records seldom lose a point (the
 * limit is a Bonferroni t on the prediction by the other points, 0.1 % per record,
 * fit_core.c; the screening's trimmed scale makes it somewhat more). 400 clean
 * records lose a point in 3 here; the bisquare's zero weights used before lost one
 * in 9, more than the 6 allowed. */
static void test_outliers_small_record(void **state)
{
    (void)state;
    vc_fit_options o;
    vc_fit_options_default(&o);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 2026);
    int lost = 0, reps = 400;
    for (int rep = 0; rep < reps; rep++) {
        gb_record rec = {0};
        gb_kf(g, &GB_PAPER, 20, 0.15, 0, &rec);
        vc_fit_result *c = fit_rec(VC_FIT_KF, &rec, &o);
        lost += c->n_outliers > 0;
        vc_fit_result_free(&c);
        if (rep < 50) {
            rec.d[2 * 7 + 1] += 2.0; /* a glitch of 13 noise standard deviations on row 7 */
            vc_fit_result *b = fit_rec(VC_FIT_KF, &rec, &o);
            if (b->n_outliers != 1 || b->outlier_line[0] != 7 + 2)
                fail_msg("record %d: %d outliers (first line %d), the glitch on line 9 expected",
                         rep, b->n_outliers, b->n_outliers ? b->outlier_line[0] : 0);
            assert_int_equal(b->n_outliers_shown, 1);
            assert_int_equal(b->outlier_shown_line[0], 9);
            assert_true(fabs(b->outlier_resid[0] - 2.0) < 5 * 0.15);
            assert_true(fabs(b->outlier_score[0]) > b->outlier_crit);
            assert_true(b->outlier_crit > 3.0 && b->outlier_crit < 6.0);
            vc_fit_result_free(&b);
        }
        gb_free(&rec);
    }
    print_message("# clean 20-point records that lost a point: %d of %d\n", lost, reps);
    assert_true(lost <= 6);
    gsl_rng_free(g);
}

static void test_outliers_kf(void **state)
{
    (void)state;
    vc_fit_options o;
    vc_fit_options_default(&o);
    for (unsigned long seed = 1; seed <= 20; seed++) {
        gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
        gsl_rng_set(g, seed);
        gb_record clean = {0}, dirty = {0};
        gb_kf(g, &GB_PAPER, 31, 0.15, 0, &clean);
        gsl_rng_set(g, seed);
        gb_kf(g, &GB_PAPER, 31, 0.15, 1, &dirty);
        vc_fit_result *a = fit_rec(VC_FIT_KF, &clean, &o), *b = fit_rec(VC_FIT_KF, &dirty, &o);
        const vc_fit_param *pa = vc_fit_param_get(a, "Kf"), *pb = vc_fit_param_get(b, "Kf");
        double half = 0.5 * (pa->hi - pa->lo);
        if (!(fabs(pb->value - pa->value) < half))
            fail_msg("seed %lu: two outliers moved Kf by %g, interval half-width %g", seed,
                     pb->value - pa->value, half);
        /* the two injected rows are among the rejected (comment-free: line = row + 2) */
        int found = 0;
        for (int q = 0; q < b->n_outliers; q++)
            found += b->outlier_line[q] == 31 / 3 + 2 || b->outlier_line[q] == 2 * 31 / 3 + 2;
        assert_int_equal(found, 2);
        /* without the robust step the same outliers do move it by more */
        vc_fit_options plain = o;
        plain.robust = 0;
        vc_fit_result *c = fit_rec(VC_FIT_KF, &dirty, &plain);
        assert_int_equal(c->n_outliers, 0);
        assert_true(c->param[0].hi - c->param[0].lo > 3.0 * (pa->hi - pa->lo));
        vc_fit_result_free(&c);
        vc_fit_result_free(&a);
        vc_fit_result_free(&b);
        gb_free(&clean);
        gb_free(&dirty);
        gsl_rng_free(g);
    }
}

/* ---- conditioning, Kf(x), Hall ---- */

typedef struct {
    int warnings;
    char last[400];
} log_count;

static void count_log(int level, const char *msg, void *user)
{
    log_count *c = user;
    if (level > 0) {
        c->warnings++;
        snprintf(c->last, sizeof c->last, "%s", msg);
    }
}

static void test_dynamic_conditioning(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 7);
    log_count lc = {0};
    vc_fit_options o;
    vc_fit_options_default(&o);
    o.log = count_log;
    o.log_user = &lc;
    gb_record rec = {0};
    gb_dynamic(g, &GB_PAPER, 3000, 1e4, 10e-3, 0.5e-3, 1e-6, 1, &rec);
    vc_fit_result *r = fit_rec(VC_FIT_DYNAMIC, &rec, &o);
    assert_true(r->dyn.ill_conditioned);
    assert_true(r->dyn.cond > o.cond_warn);
    assert_int_equal(lc.warnings, 1);
    assert_non_null(strstr(lc.last, "poorly conditioned"));
    vc_fit_result_free(&r);
    gb_free(&rec);
    /* the well-excited record does not warn */
    gb_dynamic(g, &GB_PAPER, 3000, 1e4, 10e-3, 0.5e-3, 1e-6, 0, &rec);
    r = fit_rec(VC_FIT_DYNAMIC, &rec, &o);
    assert_false(r->dyn.ill_conditioned);
    assert_int_equal(lc.warnings, 1);
    vc_fit_result_free(&r);
    gb_free(&rec);
    gsl_rng_free(g);
}

/* Summation by parts: the filter's derivative equals the e-weighted one-step
 * differences (the identity the dynamic fit rests on). */
static void test_filter_identity(void **state)
{
    (void)state;
    enum { N = 200, W = 15, M = 7 };
    double x[N], v[N], h = 1e-3;
    for (int j = 0; j < N; j++)
        x[j] = sin(0.05 * j) + 0.3 * cos(0.11 * j * j / N);
    vc_error err;
    assert_int_equal(vc_lrf_centred(x, N, h, W, VC_LRF_LINE, NULL, v, NULL, &err), VC_OK);
    double S2 = 0.0;
    for (int q = -M; q <= M; q++)
        S2 += q * q;
    for (int j = M; j < N - M; j++) {
        double s = 0.0, e = 0.0;
        for (int k = -M + 1; k <= M; k++) {
            e += -(double)(k - 1) / S2;
            s += e * (x[j + k] - x[j + k - 1]) / h;
        }
        assert_true(fabs(s - v[j]) < 1e-9 * fmax(1.0, fabs(v[j])));
    }
}

static void test_kfx_limit_and_order(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 11);
    vc_fit_options o;
    vc_fit_options_default(&o);
    o.kfx_limit = 0.96;
    gb_record rec = {0};
    gb_kfx(g, &GB_PAPER, 61, 0.01, 0, &rec);
    vc_fit_result *r = fit_rec(VC_FIT_KFX, &rec, &o);
    /* the truth is a quartic: BIC picks 4 (or, rarely, 5 or 6) but not 2 */
    assert_true(r->kfx.order >= 4 && r->kfx.order <= 6);
    assert_true(r->kfx.limit_lo_found && r->kfx.limit_hi_found);
    /* truth: Kf(x) = 0.96 Kf(0.3 mm) where 0.035 u^2 + 0.025 u^4 = 0.04 */
    double u2 = (-0.035 + sqrt(0.035 * 0.035 + 4 * 0.025 * 0.04)) / (2 * 0.025);
    double xl = 0.3e-3 - sqrt(u2) * 6e-3, xh = 0.3e-3 + sqrt(u2) * 6e-3;
    assert_true(fabs(r->kfx.x_limit_lo - xl) < 0.1e-3);
    assert_true(fabs(r->kfx.x_limit_hi - xh) < 0.1e-3);
    assert_true(fabs(vc_fit_kfx_eval(r, 0.3e-3) - gb_kfx_truth(&GB_PAPER, 0.3e-3)) < 0.05);
    assert_false(r->kfx.offset_fitted);
    vc_fit_result_free(&r);
    /* at +-0.5 A the weight offset F0 is separable and recovered */
    for (int j = 0; j < rec.n; j += 2) {
        rec.d[3 * j + 1] = -0.5;
        rec.d[3 * j + 2] = -0.5 * gb_kfx_truth(&GB_PAPER, rec.d[3 * j]) + gsl_ran_gaussian(g, 0.01);
    }
    for (int j = 0; j < rec.n; j++)
        rec.d[3 * j + 2] += GB_PAPER.f0_N;
    r = fit_rec(VC_FIT_KFX, &rec, &o);
    assert_true(r->kfx.offset_fitted);
    assert_covers(r, "F0", GB_PAPER.f0_N);
    assert_covers(r, "Kf_center", gb_kfx_truth(&GB_PAPER, 0.3e-3));
    vc_fit_result_free(&r);
    gb_free(&rec);
    gsl_rng_free(g);
}

static void test_hall(void **state)
{
    (void)state;
    vc_fit_options o;
    vc_fit_options_default(&o);
    vc_fit_result *r = fit_file(VC_FIT_HALL, "data/bench/hall_slow.csv", &o);
    /* s = U_f^2 - U_r^2 = 4 U_q a x + ...: k close to 1 / (4 * 2.5 * 100) m/V^2 */
    assert_true(fabs(vc_fit_param_get(r, "k")->value / 1e-3 - 1.0) < 0.1);
    assert_true(r->hall.max_dev_pct > 1.0 && r->hall.max_dev_pct < 5.0);
    assert_true(r->hall.max_dev_hi_pct < 0.25 * r->hall.max_dev_pct);
    assert_true(r->hall.order >= 2);
    /* the higher-order map turns the sensors' voltages back into the position */
    for (double xt = -5e-3; xt <= 5e-3; xt += 1e-3) {
        double uf, ur;
        gb_hall_u(xt, &uf, &ur);
        double s = uf * uf - ur * ur, x = 0.0;
        for (int j = r->hall.order; j >= 0; j--)
            x = x * s + r->hall.coef[j];
        if (fabs(x - xt) > 0.05e-3)
            fail_msg("map(s(%g mm)) = %g mm", xt * 1e3, x * 1e3);
    }
    vc_fit_result_free(&r);
    /* fast movements: the laser lag makes a hysteresis loop of about 8 % (paper) that no
     * map of s removes */
    /* an ideal linear pair: k and x0 recovered within their intervals, and the linear
     * map's deviation is only the noise (5 um of laser noise is 0.04 % of 12 mm) */
    r = fit_file(VC_FIT_HALL, "data/bench/hall_ideal.csv", &o);
    assert_covers(r, "k", GB_HALL_K);
    assert_covers(r, "x0", 0.2e-3);
    assert_true(r->hall.max_dev_pct < 0.5);
    vc_fit_result_free(&r);
    r = fit_file(VC_FIT_HALL, "data/bench/hall_fast.csv", &o);
    assert_true(r->hall.max_dev_pct > 6.0 && r->hall.max_dev_pct < 10.0);
    assert_true(r->hall.max_dev_hi_pct > 5.0);
    vc_fit_result_free(&r);
}

/* ---- write-back ---- */

static void test_update_ini(void **state)
{
    (void)state;
    const char *text = "# a design\n[coil]\nturns = 218 ; paper\n\n[plant]\n; measured values\n"
                       "kf = 30 N/A   ; old guess\n\n[control]\nkf = auto\n";
    const char *keys[2] = {"plant.kf", "plant.r"};
    double vals[2] = {35.72, 12.6};
    char *t = vc_fit_update_ini(text, 2, keys, vals, "from the bench");
    assert_non_null(t);
    assert_non_null(strstr(t, "# a design\n[coil]\nturns = 218 ; paper\n"));
    assert_non_null(strstr(t, "; measured values\nkf = 35.72 N/A ; from the bench\n"
                              "r = 12.6 ohm ; from the bench\n"));
    assert_non_null(strstr(t, "[control]\nkf = auto\n"));
    assert_null(strstr(t, "old guess"));
    free(t);
    /* missing section appended */
    const char *k3[1] = {"plant.l"};
    double v3[1] = {10.64e-3};
    t = vc_fit_update_ini("[coil]\nturns = 218\n", 1, k3, v3, NULL);
    assert_string_equal(t, "[coil]\nturns = 218\n\n[plant]\nl = 10.64 mH\n");
    free(t);
    char p[256];
    vc_fit_update_path("data/designs/grand_key.ini", p, sizeof p);
    assert_string_equal(p, "data/designs/grand_key.fitted.ini");
    vc_fit_update_path("a.b/design", p, sizeof p);
    assert_string_equal(p, "a.b/design.fitted.ini");
    vc_fit_update_path("out/key.fitted.ini", p, sizeof p);
    assert_string_equal(p, "out/key.fitted.ini");
}

/* `fit dynamic --update` writes a loadable copy with all three plant keys. */
/* The write-back as a library call (fit_writeback.c): a kf fit into a temporary copy of
 * the design, the fitted copy loading with plant.kf and control.kf the fitted value (6
 * significant digits) and the record and date in the key's comment; a second update
 * merges into that copy and lists the value it replaces; the design itself unchanged. */
static void test_write_update_lib(void **state)
{
    (void)state;
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all("data/designs/grand_key.ini", &text, NULL, &err), VC_OK);
    char *design = vc_test_tmpfile(text, ".ini");
    vc_csv *csv = NULL;
    vc_fit_data d;
    double *tbuf = NULL;
    vc_fit_result *r = NULL;
    vc_fit_options fo;
    vc_fit_options_default(&fo);
    assert_int_equal(vc_fit_record_read(VC_FIT_KF, "data/bench/kf.csv", NULL, &csv, &err), VC_OK);
    assert_int_equal(vc_fit_data_from_csv(VC_FIT_KF, csv, &d, &tbuf, &err), VC_OK);
    assert_int_equal(vc_fit_run(VC_FIT_KF, &d, &fo, &r, &err), VC_OK);
    double kf = vc_fit_param_get(r, "Kf")->value;
    vc_fit_writeback wb;
    for (int pass = 0; pass < 2; pass++) {
        if (vc_fit_write_update(design, "data/bench/kf.csv", "2026-01-02T03:04:05Z", 0.95, r, &wb,
                                &err) != VC_OK)
            fail_msg("write-back: %s", err.msg);
        assert_int_equal(wb.merged, pass);
        assert_int_equal(wb.n_keys, 2); /* plant.kf and control.kf */
        assert_int_equal(wb.n_replaced, pass ? 1 : 0); /* the first update's plant.kf */
        char fitted[300];
        vc_fit_update_path(design, fitted, sizeof fitted);
        assert_string_equal(wb.fitted, fitted);
        vc_design_file *df = NULL;
        if (vc_design_load(fitted, NULL, 0, &df, &err) != VC_OK)
            fail_msg("%s does not load: %s", fitted, err.msg);
        assert_true(vc_test_reldiff(df->d.plant.kf_N_per_A, kf) < 1e-5);
        assert_true(vc_test_reldiff(df->d.control.kf_N_per_A, kf) < 1e-5);
        vc_design_free(&df);
        char *ft = NULL;
        assert_int_equal(vc_file_read_all(fitted, &ft, NULL, &err), VC_OK);
        assert_non_null(strstr(ft, "vcoil fit kf data/bench/kf.csv 2026-01-02T03:04:05Z"));
        free(ft);
        vc_guard_reset_inputs(); /* the next update reads the fitted copy again */
    }
    char *after = NULL;
    assert_int_equal(vc_file_read_all(design, &after, NULL, &err), VC_OK);
    assert_string_equal(after, text); /* the original is an input, never replaced */
    free(after);
    free(text);
    vc_fit_result_free(&r);
    free(tbuf);
    vc_csv_free(&csv);
    unlink(wb.fitted);
    unlink(design);
    free(design);
}

static void test_cli_update(void **state)
{
    (void)state;
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all("data/designs/grand_key.ini", &text, NULL, &err), VC_OK);
    char *design = vc_test_tmpfile(text, ".ini");
    free(text);
    char *out, *errs;
    assert_int_equal(run_fit(&out, &errs, "dynamic", "data/bench/dynamic.csv", "--json",
                             "--update", design, NULL),
                     0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    char fitted[300];
    vc_fit_update_path(design, fitted, sizeof fitted);
    assert_string_equal(cJSON_GetObjectItem(j, "fitted_design")->valuestring, fitted);
    vc_design_file *df = NULL;
    if (vc_design_load(fitted, NULL, 0, &df, &err) != VC_OK)
        fail_msg("%s does not load: %s", fitted, err.msg);
    /* written with 6 significant digits, to the plant and to the controller */
    double kf = jnum(j, "Kf_N_per_A"), rr = jnum(j, "R_ohm"), ll = jnum(j, "L_H");
    assert_true(vc_test_reldiff(df->d.plant.kf_N_per_A, kf) < 1e-5);
    assert_true(vc_test_reldiff(df->d.plant.r_ohm, rr) < 1e-5);
    assert_true(vc_test_reldiff(df->d.plant.l_H, ll) < 1e-5);
    assert_true(vc_test_reldiff(df->d.control.kf_N_per_A, kf) < 1e-5);
    assert_true(vc_test_reldiff(df->d.control.r_ohm, rr) < 1e-5);
    assert_true(vc_test_reldiff(df->d.control.l_H, ll) < 1e-5);
    /* what `transient` simulates and `firmware` writes are now the measured values, not
     * the model's (Kf 39.5 N/A, R 10.8 ohm, L 7.15 mH for this design) */
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    vc_fw_params fw;
    vc_tran_params pl;
    assert_int_equal(vc_ctl_from_design(&df->d, &co, &fw, &pl, &err), VC_OK);
    assert_true(vc_test_reldiff(fw.kf_N_per_A, kf) < 1e-5);
    assert_true(vc_test_reldiff(fw.r_ohm, rr) < 1e-5);
    assert_true(vc_test_reldiff(fw.l_H, ll) < 1e-5);
    assert_true(vc_test_reldiff(pl.kf_N_per_A, kf) < 1e-5);
    assert_true(vc_test_reldiff(pl.r_ref_ohm, rr) < 1e-5);
    assert_true(vc_test_reldiff(pl.l_H, ll) < 1e-5);
    vc_design_free(&df);
    /* the original design's controller uses the model, far from the measured values */
    assert_int_equal(vc_design_load(design, NULL, 0, &df, &err), VC_OK);
    assert_int_equal(vc_ctl_from_design(&df->d, &co, &fw, &pl, &err), VC_OK);
    assert_true(vc_test_reldiff(fw.kf_N_per_A, kf) > 0.05);
    vc_design_free(&df);
    /* comments of the original survive, the original is untouched */
    char *ft = NULL;
    assert_int_equal(vc_file_read_all(fitted, &ft, NULL, &err), VC_OK);
    assert_non_null(strstr(ft, "; paper 2.6: N = 218 keeps within 2 A and 15 V"));
    assert_non_null(strstr(ft, "vcoil fit dynamic data/bench/dynamic.csv"));
    free(ft);
    assert_int_equal(vc_file_read_all(design, &ft, NULL, &err), VC_OK);
    assert_null(strstr(ft, "vcoil fit"));
    free(ft);
    cJSON_Delete(j);
    free(out);
    free(errs);
    /* a second record updates the fitted copy in place: its Kf replaces the dynamic
     * one, R and L stay */
    assert_int_equal(run_fit(&out, &errs, "kf", "data/bench/kf.csv", "--json", "--update", fitted,
                             NULL),
                     0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    assert_string_equal(cJSON_GetObjectItem(j, "fitted_design")->valuestring, fitted);
    double kf2 = jnum(j, "Kf_N_per_A");
    assert_true(vc_test_reldiff(kf2, kf) > 1e-4);
    assert_int_equal(vc_design_load(fitted, NULL, 0, &df, &err), VC_OK);
    assert_true(vc_test_reldiff(df->d.plant.kf_N_per_A, kf2) < 1e-5);
    assert_true(vc_test_reldiff(df->d.control.kf_N_per_A, kf2) < 1e-5);
    assert_true(vc_test_reldiff(df->d.plant.r_ohm, rr) < 1e-5);
    assert_true(vc_test_reldiff(df->d.plant.l_H, ll) < 1e-5);
    vc_design_free(&df);
    cJSON_Delete(j);
    free(out);
    free(errs);
    /* kfx writes its table next to the fitted copy (test_fit_update.c checks its use) */
    assert_int_equal(run_fit(&out, &errs, "kfx", "data/bench/kfx.csv", "--update", design, NULL),
                     0);
    assert_non_null(strstr(out, "plant.kfx = "));
    free(out);
    free(errs);
    char table[320];
    snprintf(table, sizeof table, "%.*s.kfx.csv", (int)(strlen(fitted) - strlen(".fitted.ini")),
             fitted);
    assert_int_equal(unlink(table), 0);
    unlink(fitted);
    unlink(design);
    free(design);
}

/* ---- the command ---- */

static void test_cli_json_and_plot(void **state)
{
    (void)state;
    char *out, *errs;
    char png[] = "/tmp/vcfit_plotXXXXXX.png";
    int fd = mkstemps(png, 4);
    close(fd);
    assert_int_equal(run_fit(&out, &errs, "kf", "data/bench/kf.csv", "--json", "--plot", png,
                             NULL),
                     0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_non_null(strstr(errs, "Kf")); /* the summary went to stderr */
    double kf = jnum(j, "Kf_N_per_A");
    const cJSON *ci = cJSON_GetObjectItem(j, "Kf_N_per_A_ci95");
    assert_true(cJSON_IsArray(ci) && cJSON_GetArraySize(ci) == 2);
    assert_true(cJSON_GetArrayItem(ci, 0)->valuedouble < kf &&
                kf < cJSON_GetArrayItem(ci, 1)->valuedouble);
    assert_true(jnum(j, "r2") > 0.999);
    assert_int_equal((int)jnum(j, "n_points"), 29);
    assert_int_equal((int)jnum(j, "n_outliers"), 2);
    /* equal to the library's own fit */
    vc_fit_options o;
    vc_fit_options_default(&o);
    vc_fit_result *r = fit_file(VC_FIT_KF, "data/bench/kf.csv", &o);
    assert_true(fabs(kf - r->param[0].value) < 1e-12 * kf);
    vc_fit_result_free(&r);
    cJSON_Delete(j);
    free(out);
    free(errs);
    char *pngdata = NULL;
    size_t len = 0;
    vc_error err;
    assert_int_equal(vc_file_read_all(png, &pngdata, &len, &err), VC_OK);
    assert_true(len > 1000 && memcmp(pngdata, "\x89PNG", 4) == 0);
    free(pngdata);
    unlink(png);
    /* every kind runs on its sample with --json and a plot */
    static const char *const kinds[][2] = {{"r", "data/bench/r.csv"},
                                           {"l", "data/bench/l_step.csv"},
                                           {"dynamic", "data/bench/dynamic.csv"},
                                           {"kfx", "data/bench/kfx.csv"},
                                           {"hall", "data/bench/hall_fast.csv"}};
    for (int k = 0; k < 5; k++) {
        int rc = run_fit(&out, &errs, kinds[k][0], kinds[k][1], "--json", "--plot", png, NULL);
        if (rc != 0)
            fail_msg("fit %s: exit %d: %s", kinds[k][0], rc, errs);
        j = cJSON_Parse(out);
        assert_non_null(j);
        assert_non_null(cJSON_GetObjectItem(j, "n_outliers"));
        cJSON_Delete(j);
        free(out);
        free(errs);
        unlink(png);
    }
}

static void test_cli_compare(void **state)
{
    (void)state;
    char *out, *errs;
    assert_int_equal(run_fit(&out, &errs, "compare", "data/bench/kf.csv", "data/bench/dynamic.csv",
                             "--json", NULL),
                     0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(j, "agree")));
    assert_true(fabs(jnum(j, "relative_difference")) < 0.005);
    cJSON_Delete(j);
    free(out);
    free(errs);
    /* a force sensor reading 3 % high disagrees */
    vc_fit_param a = {"Kf", "N_per_A", 35.72 * 1.03, 0.03, 0, 0}, b = {"Kf", "N_per_A", 35.72, 0.01, 0, 0};
    vc_fit_comparison c;
    vc_fit_compare(&a, &b, 0.95, &c);
    assert_false(c.agree);
    assert_true(c.p_value < 1e-6);
    assert_true(c.lo < c.diff && c.diff < c.hi);
}

typedef struct {
    const char *kind, *text, *where, *what;
} bad_case;

static void test_cli_bad_inputs(void **state)
{
    (void)state;
    static const bad_case cases[] = {
        {"kf", "i_A,G_N\n0,1\n1,2\n2,3\n3,4\n4,5\n", ":1:", "F_N"},
        {"kf", "i_A,F_N\n0,1\n1,2\nnan,3\n3,4\n4,5\n", ":4:", "column 'i_A': 'nan' is not a finite"},
        {"r", "i_A,V_V,T_degC\n0,0,20\n1,12,nan\n2,24,21\n3,36,22\n", ":3:", "column 'T_degC'"},
        {"kf", "# comment\ni_A,F_N\n0,1\n1,abc\n", ":4:", "column 'F_N'"},
        {"dynamic", "t_s,V_V,i_A\n0,1,0\n", ":1:", "x_m"},
        {"dynamic", "t_s,V_V,i_A,x_m\n0,1,0,0\n1e-4,1,0,1e-6\n", ":3:", "too few"},
        {"hall", "x_m,U_front_V,U_rear_V\n0,2.5,2.5\n1e-4,2.5,2.5\n2e-4,2.5,2.5\n"
                 "3e-4,2.5,2.5\n4e-4,2.5,2.5\n5e-4,2.5,2.5\n6e-4,2.5,2.5\n7e-4,2.5,2.5\n"
                 "8e-4,2.5,2.5\n9e-4,2.5,2.5\n",
         ":1:", "is constant"},
        {"l", "t_s,V_V,i_A\n"
              "0e-5,0,0\n1e-5,0,0\n2e-5,0,0\n3e-5,0,0\n4e-5,0,0\n5e-5,0,0\n6e-5,0,0\n"
              "7e-5,0,0\n8e-5,0,0\n9e-5,0,0\n10e-5,0,0\n11e-5,0,0\n12e-5,0,0\n"
              "13e-5,0,0\n14e-5,0,0\n15e-5,0,0\n16e-5,0,0\n17e-5,0,0\n18e-5,0,0\n"
              "19e-5,0,0\n20e-5,0,0\n21e-5,0,0\n",
         ":1:", "V_V is constant"},
        {"kfx", "x_m,i_A,F_N\n0,0,0\n1e-3,0,0\n2e-3,0,0\n3e-3,0,0\n4e-3,0,0\n5e-3,0,0\n"
                "6e-3,0,0\n7e-3,0,0\n",
         ":1:", "i_A is 0 in every row"},
        {"kf", "", ":", "empty"},
        {"kf", "i_A,F_N\n0,1\n1,36\n2,71\n", ":4:", "too few"},
        {"kf", "i_A,F_N\n0.5,17.8\n0.5,17.9\n0.5,17.7\n0.5,17.8\n0.5,17.9\n0.5,18\n", ":1:",
         "i_A is constant"},
        {"r", "V_V,i_A\n1,0\n1,0\n1,0\n1,0\n1,0\n1,0\n", ":1:", "i_A is constant"},
        {"l", "t_s,V_V,i_A\n0,1,0\n1,1,0\n", ":3:", "too few"},
        {"hall", "x_m,U_front_V\n0,1\n", ":1:", "U_rear_V"},
        {"l", "t_s,V_V,i_A\n0,5,0.01\n1e-5,5,0.02\n2e-5,5.01,0.03\n3e-5,5,0.04\n4e-5,5,0.05\n"
              "5e-5,5,0.06\n6e-5,5,0.07\n7e-5,5,0.08\n8e-5,5,0.09\n9e-5,5,0.1\n1e-4,5,0.1\n"
              "1.1e-4,5,0.1\n1.2e-4,5,0.1\n1.3e-4,5,0.1\n1.4e-4,5,0.1\n1.5e-4,5,0.1\n"
              "1.6e-4,5,0.1\n1.7e-4,5,0.1\n1.8e-4,5,0.1\n1.9e-4,5,0.1\n2e-4,5,0.1\n",
         ":", "before the voltage step"},
        {"kfx", "x_m,i_A,F_N\n0,0.5,17\n0,0.5,17\n0,0.5,17\n0,0.5,17\n0,0.5,17\n0,0.5,17\n"
                "0,0.5,17\n0,0.5,17\n",
         ":1:", "x_m is constant"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char *path = vc_test_tmpfile(cases[c].text, ".csv");
        char *out, *errs;
        int rc = run_fit(&out, &errs, cases[c].kind, path, NULL);
        if (rc != 2 || !strstr(errs, path) || !strstr(errs, cases[c].where) ||
            !strstr(errs, cases[c].what))
            fail_msg("case %zu (%s): exit %d, message '%s'", c, cases[c].kind, rc, errs);
        free(out);
        free(errs);
        unlink(path);
        free(path);
    }
    /* a dynamic record with the key at rest: no back-EMF excitation */
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 3);
    gb_record rec = {0};
    gb_dynamic(g, &GB_PAPER, 200, 1e4, 0.0, 0.0, 0.0, 0, &rec);
    for (int j = 0; j < rec.n; j++)
        rec.d[4 * j + 3] = 1e-3;
    char path[] = "/tmp/vcfit_dynXXXXXX.csv";
    int fd = mkstemps(path, 4);
    close(fd);
    vc_error err;
    assert_int_equal(vc_csv_write(path, NULL, rec.names, 4, rec.d, rec.n, &err), VC_OK);
    char *out, *errs;
    assert_int_equal(run_fit(&out, &errs, "dynamic", path, NULL), 2);
    assert_non_null(strstr(errs, "x_m is constant"));
    assert_non_null(strstr(errs, ":1:"));
    free(out);
    free(errs);
    unlink(path);
    gb_free(&rec);
    gsl_rng_free(g);
    /* usage errors */
    assert_int_equal(run_fit(&out, &errs, "frob", "x.csv", NULL), 1);
    free(out);
    free(errs);
    assert_int_equal(run_fit(&out, &errs, "kf", NULL), 1);
    free(out);
    free(errs);
    assert_int_equal(run_fit(&out, &errs, "--help", NULL), 0);
    assert_non_null(strstr(out, "usage: vcoil fit"));
    free(out);
    free(errs);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_samples_match_generator),
        cmocka_unit_test(test_recover_samples),
        cmocka_unit_test(test_coverage_kf_r),
        cmocka_unit_test(test_coverage_l),
        cmocka_unit_test(test_coverage_dynamic),
        cmocka_unit_test(test_coverage_kfx),
        cmocka_unit_test(test_coverage_hall),
        cmocka_unit_test(test_coverage_compare),
        cmocka_unit_test(test_outliers_kf),
        cmocka_unit_test(test_outliers_small_record),
        cmocka_unit_test(test_dynamic_conditioning),
        cmocka_unit_test(test_filter_identity),
        cmocka_unit_test(test_kfx_limit_and_order),
        cmocka_unit_test(test_hall),
        cmocka_unit_test(test_update_ini),
        cmocka_unit_test(test_cli_update),
        cmocka_unit_test(test_write_update_lib),
        cmocka_unit_test(test_cli_json_and_plot),
        cmocka_unit_test(test_cli_compare),
        cmocka_unit_test(test_cli_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
