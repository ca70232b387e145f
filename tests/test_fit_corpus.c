/* test_fit_corpus.c - instrument exports straight from the bench: every record of
 * tests/data/bench/ (tests/tools/gen_instrument.py, which states the truth) fits
 * without options or edits, each checked quantity's 95 % interval covers its truth
 * (truth.txt), the planted outliers and only they are rejected; the reader's pieces
 * (metadata block, --header-row, timestamps) one by one; `fit compare` on two
 * records with different column names. */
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

#include "core/csv.h"
#include "core/units.h"
#include "fit/fit.h"
#include "testutil.h"

#define CORPUS "tests/data/bench/"

static vc_fit_result *fit_path(vc_fit_kind k, const char *path, const vc_fit_record_opts *ro)
{
    vc_csv *c = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_fit_data d;
    double *tk = NULL;
    vc_fit_result *r = NULL;
    vc_fit_options o;
    vc_fit_options_default(&o);
    vc_status st = vc_fit_record_read(k, path, ro, &c, &err);
    if (st == VC_OK)
        st = vc_fit_data_from_csv(k, c, &d, &tk, &err);
    if (st == VC_OK)
        st = vc_fit_run(k, &d, &o, &r, &err);
    if (st != VC_OK)
        fail_msg("%s: %s:%d: %s", path, err.file, err.line, err.msg);
    free(tk);
    vc_csv_free(&c);
    return r;
}

/* Every line of truth.txt: the record fits as exported, the interval covers the truth. */
static void test_corpus_covers_truth(void **state)
{
    (void)state;
    FILE *fp = fopen(CORPUS "truth.txt", "r");
    assert_non_null(fp);
    char line[512], prev[128] = "";
    int checks = 0, records = 0;
    vc_fit_result *r = NULL;
    while (fgets(line, sizeof line, fp)) {
        char file[128], kind[16], q[32];
        double truth;
        if (line[0] == '#' || sscanf(line, "%127s %15s %31s %lf", file, kind, q, &truth) != 4)
            continue;
        if (strcmp(file, prev) != 0) {
            vc_fit_result_free(&r);
            char path[256];
            snprintf(path, sizeof path, CORPUS "%s", file);
            int k = vc_fit_kind_parse(kind);
            assert_true(k >= 0);
            r = fit_path((vc_fit_kind)k, path, NULL);
            snprintf(prev, sizeof prev, "%s", file);
            records++;
        }
        checks++;
        if (strcmp(q, "n_outliers") == 0) {
            print_message("# %-22s %-8s outliers %d (planted %g)\n", file, kind, r->n_outliers,
                          truth);
            assert_int_equal(r->n_outliers, (int)truth);
            continue;
        }
        const vc_fit_param *p = vc_fit_param_get(r, q);
        if (!p)
            fail_msg("%s: no parameter %s", file, q);
        print_message("# %-22s %-8s %-10s %.6g in [%.6g, %.6g], truth %.6g\n", file, kind, q,
                      p->value, p->lo, p->hi, truth);
        if (!(p->lo <= truth && truth <= p->hi))
            fail_msg("%s: %s = %g, 95 %% interval [%g, %g] misses the truth %g", file, q,
                     p->value, p->lo, p->hi, truth);
    }
    fclose(fp);
    vc_fit_result_free(&r);
    assert_true(records >= 8);
    assert_true(checks >= 20);
}

static vc_csv *read_kf(const char *text, int header_row, vc_error *err, vc_status *st)
{
    vc_fit_record_opts ro = {.header_row = header_row};
    vc_csv *c = NULL;
    *st = vc_fit_record_parse(VC_FIT_KF, text, "mem.csv", &ro, &c, err);
    return c;
}

/* The header after a metadata block (also one as wide as the data), or given. */
static void test_metadata_block(void **state)
{
    (void)state;
    vc_error err;
    vc_status st;
    /* metadata lines as wide as the data, a units row, comments and blanks between */
    const char *t = "Device,X\nRange,10 N\n# note\n\ni,F\nmA,N\n100,3.5\n200,7.1\n300,10.7\n";
    vc_csv *c = read_kf(t, 0, &err, &st);
    assert_int_equal(st, VC_OK);
    assert_int_equal(c->header_line, 5);
    assert_int_equal(c->n_meta, 2);
    assert_int_equal(c->n_rows, 3);
    assert_int_equal(c->line[0], 7);
    assert_true(fabs(c->data[0] - 0.1) < 1e-15); /* i in A from mA */
    vc_csv_free(&c);
    /* forced: --header-row 5 gives the same; 2 makes a metadata line the header */
    c = read_kf(t, 5, &err, &st);
    assert_int_equal(st, VC_OK);
    assert_int_equal(c->header_line, 5);
    vc_csv_free(&c);
    c = read_kf(t, 2, &err, &st);
    assert_int_equal(st, VC_ERR_INPUT);
    assert_int_equal(err.line, 6); /* i,F read as its units row, then mA,N */
    assert_non_null(strstr(err.msg, "column 'Range': 'mA' is not a number"));
    c = read_kf(t, 4, &err, &st);
    assert_int_equal(st, VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "header row 4 is blank"));
    c = read_kf(t, 40, &err, &st);
    assert_int_equal(st, VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "the file has 9 lines"));
    /* a bad first row is not taken for a header: the reader names it */
    c = read_kf("i_A,F_N\n0,abc\n1,2\n2,3\n", 0, &err, &st);
    assert_int_equal(st, VC_ERR_INPUT);
    assert_int_equal(err.line, 2);
    assert_non_null(strstr(err.msg, "'abc' is not a number"));
}

/* Timestamps: ISO 8601 date-times (offsets, 'Z', a space), elapsed hh:mm:ss.s and
 * mm:ss.s, counted from the first row; a timestamp column where a force belongs is
 * refused. */
static void test_timestamps(void **state)
{
    (void)state;
    const char *t = "Time,Voltage (V),Current (A)\n"
                    "2026-12-31T23:59:59.500Z,0,0\n"
                    "2027-01-01 00:59:59.750+01:00,1,0.01\n" /* 0.25 s later */
                    "2027-01-01T00:00:01Z,1,0.02\n"
                    "2027-01-01T00:00:01.25,1,0.03\n";
    vc_fit_record_opts ro = {0};
    vc_csv *c = NULL;
    vc_error err;
    assert_int_equal(vc_fit_record_parse(VC_FIT_L, t, "mem.csv", &ro, &c, &err), VC_OK);
    int tc = vc_csv_col(c, "t_s");
    const double want[] = {0.0, 0.25, 1.5, 1.75};
    for (int j = 0; j < 4; j++)
        assert_true(fabs(vc_csv_at(c, j, tc) - want[j]) < 1e-6);
    vc_csv_free(&c);
    const char *e = "Elapsed;Voltage;Current\n;V;mA\n01:59:59,5;0;0\n02:00:00,0;1;1\n"
                    "02:00:01,25;1;2\n";
    assert_int_equal(vc_fit_record_parse(VC_FIT_L, e, "mem.csv", &ro, &c, &err), VC_OK);
    tc = vc_csv_col(c, "t_s");
    assert_true(fabs(vc_csv_at(c, 2, tc) - 1.75) < 1e-9);
    assert_true(fabs(vc_csv_at(c, 2, vc_csv_col(c, "i_A")) - 2e-3) < 1e-15);
    vc_csv_free(&c);
    const char *m = "t,V_V,i_A\n00:01.5,0,0\n00:02.0,1,1\n00:03.5,1,2\n";
    assert_int_equal(vc_fit_record_parse(VC_FIT_L, m, "mem.csv", &ro, &c, &err), VC_OK);
    assert_true(fabs(vc_csv_at(c, 2, vc_csv_col(c, "t_s")) - 2.0) < 1e-12);
    vc_csv_free(&c);
    const char *f = "Current (A),Force\n0.1,2026-01-01T00:00:00Z\n0.2,2026-01-01T00:00:01Z\n";
    assert_int_equal(vc_fit_record_parse(VC_FIT_KF, f, "mem.csv", &ro, &c, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "holds timestamps, not a force"));
    /* not a date: a month 13, a minute 61 */
    const char *bad = "Time,V_V,i_A\n2026-13-01T00:00:00,0,0\n2026-12-01T00:00:00,1,1\n";
    assert_int_equal(vc_fit_record_parse(VC_FIT_L, bad, "mem.csv", &ro, &c, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "'2026-13-01T00:00:00' is not a number"));
}

/* Units of the bench: kgf, gf, lbf, ozf, mN, degF, in, um, mohm against their SI. */
static void test_bench_units(void **state)
{
    (void)state;
    const struct {
        const char *text;
        vc_dim dim;
        double si;
    } u[] = {
        {"1 kgf", VC_DIM_FORCE, 9.80665},      {"1000 gf", VC_DIM_FORCE, 9.80665},
        {"1 lbf", VC_DIM_FORCE, 4.4482216152605}, {"16 ozf", VC_DIM_FORCE, 4.4482216152605},
        {"1500 mN", VC_DIM_FORCE, 1.5},        {"212 degF", VC_DIM_TEMPERATURE, 373.15},
        {"32 degF", VC_DIM_TEMPERATURE, 273.15}, {"1 in", VC_DIM_LENGTH, 0.0254},
        {"25 um", VC_DIM_LENGTH, 25e-6},       {"250 mohm", VC_DIM_RESISTANCE, 0.25},
        {"2 kohm", VC_DIM_RESISTANCE, 2000.0}, {"1.5 min", VC_DIM_TIME, 90.0},
    };
    for (size_t k = 0; k < sizeof u / sizeof u[0]; k++) {
        double v = 0.0;
        vc_error err;
        assert_int_equal(vc_units_parse(u[k].text, u[k].dim, &v, &err), VC_OK);
        if (!(fabs(v - u[k].si) < 1e-12 * fabs(u[k].si)))
            fail_msg("%s = %.17g, %.17g expected", u[k].text, v, u[k].si);
    }
}

/* fit compare on two records whose columns are named differently: found by their
 * words and units, or mapped per record. */
static void test_compare_two_layouts(void **state)
{
    (void)state;
    char *out = NULL, *errs = NULL;
    int rc = vc_test_vcoil_run("fit compare " CORPUS "loadcell_kf_kgf.csv " CORPUS
                               "daq_dynamic.tsv --json",
                               &out, &errs);
    if (rc != 0)
        fail_msg("exit %d: %s", rc, errs);
    assert_non_null(strstr(out, "\"agree\":\ttrue"));
    free(out);
    free(errs);
    /* a kf record in other words, mapped with --kf-columns; the dynamic one found itself */
    char *kf = vc_test_tmpfile("Strom (mA);Kraft (kgf)\n-1000;-3,7076\n-500;-1,8863\n"
                               "0;-0,0653\n500;1,7557\n1000;3,5771\n1500;5,3983\n",
                               ".csv");
    char cmd[600];
    snprintf(cmd, sizeof cmd,
             "fit compare %s " CORPUS "daq_dynamic.tsv "
             "--kf-columns 'i_A=\"Strom (mA)\",F_N=\"Kraft (kgf)\"'",
             kf);
    rc = vc_test_vcoil_run(cmd, &out, &errs);
    if (rc != 0)
        fail_msg("%s: exit %d: %s", cmd, rc, errs);
    assert_non_null(strstr(out, "they agree"));
    free(out);
    free(errs);
    /* one map for both would not fit the dynamic record: it is refused there */
    snprintf(cmd, sizeof cmd,
             "fit compare %s " CORPUS "daq_dynamic.tsv "
             "--columns 'i_A=\"Strom (mA)\",F_N=\"Kraft (kgf)\"'",
             kf);
    rc = vc_test_vcoil_run(cmd, &out, &errs);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(errs, "daq_dynamic.tsv"));
    free(out);
    free(errs);
    /* the per-record maps belong to compare */
    snprintf(cmd, sizeof cmd, "fit kf %s --kf-columns i_A=x", kf);
    assert_int_equal(vc_test_vcoil_run(cmd, &out, &errs), 1);
    free(out);
    free(errs);
    unlink(kf);
    free(kf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corpus_covers_truth),
        cmocka_unit_test(test_metadata_block),
        cmocka_unit_test(test_timestamps),
        cmocka_unit_test(test_bench_units),
        cmocka_unit_test(test_compare_two_layouts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
