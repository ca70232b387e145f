/* test_csv.c - CSV reader/writer: parsing, every rejection with its line, and a
 * bit-exact write/read round trip. */
#include <dirent.h>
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

#include "core/csv.h"
#include "testutil.h"

static void test_parse_good(void **state)
{
    (void)state;
    const char *text = "# a profile\r\n"
                       "t_s, x_m ,F_N\r\n"
                       "0,0,1.5\r\n"
                       "\n"
                       "# mid comment\n"
                       "0.001,-2.5e-3,  3\n"
                       "0.002,1e-3,4";
    vc_csv *c = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_csv_parse(text, "mem", &c, &err), VC_OK);
    assert_int_equal(c->n_cols, 3);
    assert_int_equal(c->n_rows, 3);
    assert_int_equal(c->header_line, 2);
    assert_string_equal(c->names[1], "x_m");
    assert_int_equal(vc_csv_col(c, "F_N"), 2);
    assert_int_equal(vc_csv_col(c, "v_m_per_s"), -1);
    assert_true(vc_csv_at(c, 1, 1) == -2.5e-3);
    assert_true(vc_csv_at(c, 2, 2) == 4.0);
    assert_int_equal(c->line[1], 6);
    assert_int_equal(c->line[2], 7);
    int idx[2];
    const char *need[] = {"F_N", "t_s"};
    assert_int_equal(vc_csv_require(c, need, 2, idx, &err), VC_OK);
    assert_int_equal(idx[0], 2);
    assert_int_equal(idx[1], 0);
    assert_int_equal(vc_csv_check_increasing(c, 0, &err), VC_OK);
    assert_int_equal(vc_csv_check_increasing(c, 1, &err), VC_ERR_INPUT);
    assert_int_equal(err.line, 6); /* x goes down on the second data row */
    const char *missing[] = {"t_s", "v_m_per_s"};
    assert_int_equal(vc_csv_require(c, missing, 2, idx, &err), VC_ERR_INPUT);
    assert_int_equal(err.line, 2);
    assert_non_null(strstr(err.msg, "v_m_per_s"));
    assert_int_equal(vc_csv_check_rows(c, 4, &err), VC_ERR_INPUT);
    vc_csv_free(&c);
    assert_null(c);
    vc_csv_free(&c); /* NULL is fine */
}

/* Every file in tests/data/bad/csv_*.L<line>.csv must be rejected with VC_ERR_INPUT
 * at that line (0: the whole file) when read as a time series with t_s. */
static void test_bad_corpus(void **state)
{
    (void)state;
    DIR *d = opendir("tests/data/bad");
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, "csv_", 4) != 0)
            continue;
        const char *L = strstr(e->d_name, ".L");
        assert_non_null(L);
        int want = atoi(L + 2);
        char path[512];
        snprintf(path, sizeof path, "tests/data/bad/%s", e->d_name);
        vc_csv *c = NULL;
        vc_error err;
        vc_error_clear(&err);
        vc_status s = vc_csv_read(path, &c, &err);
        if (s == VC_OK) {
            int t;
            const char *need[] = {"t_s"};
            s = vc_csv_require(c, need, 1, &t, &err);
            if (s == VC_OK)
                s = vc_csv_check_increasing(c, t, &err);
            vc_csv_free(&c);
        }
        if (s != VC_ERR_INPUT)
            fail_msg("%s: accepted", path);
        if (err.line != want)
            fail_msg("%s: error on line %d, expected %d (%s)", path, err.line, want, err.msg);
        assert_string_equal(err.file, path);
        n++;
    }
    closedir(d);
    assert_true(n >= 10);
}

/* %.17g round-trips every double exactly, including awkward ones. */
static void test_write_read_round_trip(void **state)
{
    (void)state;
    const char *names[] = {"t_s", "F_N"};
    enum { R = 50 };
    double data[2 * R];
    for (int i = 0; i < R; i++) {
        data[2 * i] = i * 0.1 + 1e-17 * i;
        data[2 * i + 1] = sin(i) * 1e3 / 3.0 + (i == 7 ? 5e-324 : 0);
    }
    char path[] = "/tmp/vctest_csvXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    vc_error err;
    assert_int_equal(vc_csv_write(path, "two lines\nof comment", names, 2, data, R, &err), VC_OK);
    vc_csv *c = NULL;
    assert_int_equal(vc_csv_read(path, &c, &err), VC_OK);
    assert_int_equal(c->n_rows, R);
    assert_int_equal(c->header_line, 3);
    for (int i = 0; i < R; i++) {
        assert_true(vc_csv_at(c, i, 0) == data[2 * i]);
        assert_true(vc_csv_at(c, i, 1) == data[2 * i + 1]);
    }
    double *col = vc_csv_column(c, 1);
    assert_true(col[9] == data[19]);
    free(col);
    vc_csv_free(&c);
    unlink(path);
}

/* The reader's text checks (issue 27, core/fileio.h): a CSV that is not UTF-8 is read as
 * Latin-1 and says so (the "°C" of a Windows export as the byte 0xB0 comes back as
 * U+00B0), the same bytes in UTF-8 read without the flag, and a control character is
 * refused with its line. */
static void write_bytes(const char *path, const char *bytes)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    fputs(bytes, fp);
    fclose(fp);
}

static void test_read_text_checks(void **state)
{
    (void)state;
    char path[] = "/tmp/vctest_csv_l1XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    vc_error err;
    vc_csv *c = NULL;
    write_bytes(path, "# probe at 25 \xb0" "C\nt_s,F_N\n0,1\n1,2\n");
    assert_int_equal(vc_csv_read(path, &c, &err), VC_OK);
    assert_int_equal(c->latin1, 1);
    assert_int_equal(c->n_rows, 2);
    assert_true(vc_csv_at(c, 1, 1) == 2.0);
    vc_csv_free(&c);
    write_bytes(path, "# probe at 25 \xc2\xb0" "C\nt_s,F_N\n0,1\n1,2\n");
    assert_int_equal(vc_csv_read(path, &c, &err), VC_OK);
    assert_int_equal(c->latin1, 0);
    vc_csv_free(&c);
    write_bytes(path, "t_s,F_N\n0,1\n1,\x01" "2\n");
    assert_int_equal(vc_csv_read(path, &c, &err), VC_ERR_INPUT);
    assert_null(c);
    assert_int_equal(err.line, 3);
    unlink(path);
}

static void test_write_fails_cleanly(void **state)
{
    (void)state;
    const char *names[] = {"t_s"};
    double v = 1;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_csv_write("/nonexistent-dir/x.csv", NULL, names, 1, &v, 1, &err), VC_ERR_IO);
    assert_string_equal(err.file, "/nonexistent-dir/x.csv");
    assert_int_equal(vc_csv_read("/nonexistent-dir/x.csv", &(vc_csv *){NULL}, &err), VC_ERR_IO);
}

/* Lenient (bench records): every instrument habit at once, read to the same numbers
 * as the strict file. */
static void test_lenient_layouts(void **state)
{
    (void)state;
    vc_csv_opts lo = {.lenient = 1};
    vc_error err;
    vc_csv *c = NULL;
    const char *text = "\xEF\xBB\xBF% MATLAB comment\r\n// logger comment\r\n"
                       "\"Time; s\";\"say \"\"hi\"\"\";F;\r\n"
                       "[s];;(N);\r\n"
                       "0,5;1;-2,25e-3;\r\n"
                       "# mid\r\n"
                       "1,5;2;3;\r\n";
    if (vc_csv_parse_opts(text, "mem", &lo, &c, &err) != VC_OK)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    assert_int_equal(c->sep, ';');
    assert_int_equal(c->n_cols, 3);
    assert_int_equal(c->n_rows, 2);
    assert_int_equal(c->header_line, 3);
    assert_int_equal(c->units_line, 4);
    assert_string_equal(c->names[0], "Time; s");
    assert_string_equal(c->names[1], "say \"hi\"");
    assert_string_equal(c->units[0], "s");
    assert_null(c->units[1]);
    assert_string_equal(c->units[2], "N");
    assert_true(vc_csv_at(c, 0, 0) == 0.5);
    assert_true(vc_csv_at(c, 0, 2) == -2.25e-3);
    assert_true(vc_csv_at(c, 1, 0) == 1.5);
    assert_int_equal(c->line[1], 7);
    vc_csv_free(&c);
    /* tabs detected; commas then decimal commas too */
    assert_int_equal(vc_csv_parse_opts("a\tb\n1,5\t2\n", "mem", &lo, &c, &err), VC_OK);
    assert_int_equal(c->sep, '\t');
    assert_true(vc_csv_at(c, 0, 0) == 1.5);
    vc_csv_free(&c);
    /* with ',' the comma separates: "1,5" is two fields, one too many */
    assert_int_equal(vc_csv_parse_opts("a\n1,5\n", "mem", &lo, &c, &err), VC_ERR_INPUT);
    assert_int_equal(err.line, 2);
    /* --sep given wins over detection */
    vc_csv_opts semi = {.lenient = 1, .sep = ';'};
    assert_int_equal(vc_csv_parse_opts("a,b;c\n1;2\n", "mem", &semi, &c, &err), VC_OK);
    assert_string_equal(c->names[0], "a,b");
    vc_csv_free(&c);
    /* still refused leniently: an empty value, a number after the units row that is
     * not one, an empty header column, a non-finite value */
    const char *bad[] = {"a,b\n1,\n2,3\n", "a,b\nV,A\n1,x\n", "a,,b\n1,2,3\n",
                         "a,b\n1,inf\n"};
    const int line[] = {2, 3, 1, 2};
    for (int k = 0; k < 4; k++) {
        vc_error_clear(&err);
        if (vc_csv_parse_opts(bad[k], "mem", &lo, &c, &err) != VC_ERR_INPUT)
            fail_msg("lenient case %d accepted", k);
        assert_int_equal(err.line, line[k]);
    }
}

/* A lenient row of more fields than a header may have is refused by its count
 * before the decimal commas are read (fuzz_bench found the read past the fields). */
static void test_lenient_too_many_fields(void **state)
{
    (void)state;
    char text[400] = "a;b\n";
    for (int i = 0; i < 90; i++)
        strcat(text, i ? ";1,5" : "1,5");
    strcat(text, "\n");
    vc_csv_opts lo = {.lenient = 1};
    vc_csv *c = NULL;
    vc_error err;
    assert_int_equal(vc_csv_parse_opts(text, "mem", &lo, &c, &err), VC_ERR_INPUT);
    assert_int_equal(err.line, 2);
    assert_non_null(strstr(err.msg, "65 fields, expected 2"));
}

/* The design-file contract is unchanged: none of the bench habits pass strictly. */
static void test_strict_unchanged(void **state)
{
    (void)state;
    const char *bad[] = {"\xEF\xBB\xBFt_s,x_m\n0,1\n", "\"t_s\",x_m\n0,1\n",
                         "t_s;x_m\n0;1\n",         "% c\nt_s,x_m\n0,1\n",
                         "t_s,x_m\ns,m\n0,1\n",     "t_s,x_m,\n0,1,\n",
                         "Current (A),x_m\n0,1\n"};
    for (int k = 0; k < 7; k++) {
        vc_csv *c = NULL;
        vc_error err;
        if (vc_csv_parse(bad[k], "mem", &c, &err) != VC_ERR_INPUT)
            fail_msg("strict case %d accepted", k);
        vc_csv_opts strict = {.lenient = 0};
        assert_int_equal(vc_csv_parse_opts(bad[k], "mem", &strict, &c, &err), VC_ERR_INPUT);
    }
}

/* Lenient: the header after a metadata block as wide as the data, a units row, the
 * timestamps as seconds with their columns marked (2026-12-01T00:00:00Z is 1796083200 s
 * after 1970-01-01: 20788 days); strict reading refuses the same text at line 1. */
static void test_lenient_metadata_timestamps(void **state)
{
    (void)state;
    const char *t = "Device,K2450\nMode,4-wire\nTime,I\n,mA\n"
                    "2026-12-01T00:00:00Z,1\n2026-12-01T00:00:01.5+00:00,2\n00:01:02.5,3\n";
    vc_csv_opts lo = {.lenient = 1};
    vc_csv *c = NULL;
    vc_error err;
    assert_int_equal(vc_csv_parse_opts(t, "m.csv", &lo, &c, &err), VC_OK);
    assert_int_equal(c->header_line, 3);
    assert_int_equal(c->n_meta, 2);
    assert_int_equal(c->units_line, 4);
    assert_string_equal(c->units[1], "mA");
    assert_non_null(c->is_time);
    assert_int_equal(c->is_time[0], 1);
    assert_int_equal(c->is_time[1], 0);
    assert_true(vc_csv_at(c, 0, 0) == 20788.0 * 86400.0);
    assert_true(fabs(vc_csv_at(c, 1, 0) - vc_csv_at(c, 0, 0) - 1.5) < 1e-6);
    assert_true(vc_csv_at(c, 2, 0) == 62.5);
    vc_csv_free(&c);
    vc_csv_opts strict = {.lenient = 0};
    assert_int_equal(vc_csv_parse_opts(t, "m.csv", &strict, &c, &err), VC_ERR_INPUT);
    assert_int_equal(err.line, 2);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_good),
        cmocka_unit_test(test_bad_corpus),
        cmocka_unit_test(test_write_read_round_trip),
        cmocka_unit_test(test_write_fails_cleanly),
        cmocka_unit_test(test_read_text_checks),
        cmocka_unit_test(test_lenient_layouts),
        cmocka_unit_test(test_strict_unchanged),
        cmocka_unit_test(test_lenient_too_many_fields),
        cmocka_unit_test(test_lenient_metadata_timestamps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
