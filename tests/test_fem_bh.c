/* test_fem_bh.c - B-H curves: interpolation, rejection, extrapolation, derivatives. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <string.h>

#include "fem/fem.h"

/* 1010 steel table of data/materials/1010.csv (kept here so the test does not
 * depend on the working directory). */
static const double H1010[] = {0,       238.7,   318.3,   477.5,   636.6,    795.8,
                               1114.1,  1591.5,  2387.3,  3978.9,  7957.7,   15915.5,
                               23873.2, 39788.7, 79577.5, 159155.0, 318310.0};
static const double B1010[] = {0,      0.2503, 0.35,  0.552, 0.726, 0.854, 1.029, 1.185, 1.315,
                               1.461,  1.635,  1.78,  1.87,  1.985, 2.102, 2.222, 2.43};
#define N1010 ((int)(sizeof H1010 / sizeof H1010[0]))

static void test_interpolates_table_and_is_monotone(void **state)
{
    (void)state;
    vc_fem_bh *c = NULL;
    vc_error err;
    assert_int_equal(vc_fem_bh_new(H1010, B1010, N1010, "1010", &c, &err), VC_OK);
    for (int k = 0; k < N1010; k++)
        assert_true(fabs(vc_fem_bh_H(c, B1010[k], NULL) - H1010[k]) <= 1e-9 * (1 + H1010[k]));
    /* strictly increasing H with positive slope on a fine sampling, table and tail */
    double prev = -1.0;
    for (int i = 0; i <= 4000; i++) {
        double B = 3.5 * i / 4000.0, dH;
        double H = vc_fem_bh_H(c, B, &dH);
        assert_true(H > prev);
        assert_true(dH > 0.0);
        prev = H;
    }
    vc_fem_bh_free(&c);
    assert_null(c);
    vc_fem_bh_free(&c); /* NULL is fine */
}

static void test_rejects_bad_tables(void **state)
{
    (void)state;
    vc_fem_bh *c = NULL;
    vc_error err;
    const double Hn[] = {0, 100, 90, 300}, Bn[] = {0, 0.5, 0.8, 1.0};  /* H decreases */
    assert_int_equal(vc_fem_bh_new(Hn, Bn, 4, "bad.csv", &c, &err), VC_ERR_INPUT);
    assert_null(c);
    assert_non_null(strstr(err.msg, "point 3"));
    assert_string_equal(err.file, "bad.csv");
    const double Hb[] = {0, 100, 200, 300}, Bb[] = {0, 0.5, 0.5, 1.0}; /* B flat */
    assert_int_equal(vc_fem_bh_new(Hb, Bb, 4, "flat", &c, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "B must strictly increase"));
    const double Hs[] = {10, 100, 200}, Bs[] = {0, 0.5, 1.0}; /* not at (0, 0) */
    assert_int_equal(vc_fem_bh_new(Hs, Bs, 3, NULL, &c, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "(0, 0)"));
    assert_int_equal(vc_fem_bh_new(Hs, Bs, 2, NULL, &c, &err), VC_ERR_INPUT);
    const double Hf[] = {0, NAN, 200}, Bf[] = {0, 0.5, 1.0};
    assert_int_equal(vc_fem_bh_new(Hf, Bf, 3, NULL, &c, &err), VC_ERR_INPUT);
}

/* Above the table the differential permeability falls to mu0 and never below:
 * dB/dH >= mu0 everywhere, and within 1e-6 of mu0 twenty widths past the end. */
static void test_extrapolation_slope_tends_to_mu0(void **state)
{
    (void)state;
    vc_fem_bh *c = NULL;
    vc_error err;
    assert_int_equal(vc_fem_bh_new(H1010, B1010, N1010, "1010", &c, &err), VC_OK);
    double Bl = B1010[N1010 - 1], Bc = B1010[N1010 - 1] - B1010[N1010 - 2];
    double dl, dr;
    double Hl = vc_fem_bh_H(c, Bl - 1e-9, &dl), Hr = vc_fem_bh_H(c, Bl + 1e-9, &dr);
    assert_true(fabs(Hl - Hr) < 3.0 * dl * 2e-9); /* continuous */
    assert_true(fabs(dl - dr) < 1e-6 * dl);  /* and C1 */
    for (int i = 0; i <= 200; i++) {
        double B = Bl + 30.0 * Bc * i / 200.0, dH;
        vc_fem_bh_H(c, B, &dH);
        assert_true(1.0 / dH >= VC_FEM_MU0 * (1.0 - 1e-12));
    }
    double dH;
    vc_fem_bh_H(c, Bl + 20.0 * Bc, &dH);
    assert_true(fabs(1.0 / dH / VC_FEM_MU0 - 1.0) < 1e-6);
    /* a table already flatter than mu0 at its end continues with mu0 exactly */
    const double Hx[] = {0, 1000, 1e6}, Bx[] = {0, 1.0, 1.5};
    vc_fem_bh *c2 = NULL;
    assert_int_equal(vc_fem_bh_new(Hx, Bx, 3, "flat end", &c2, &err), VC_OK);
    vc_fem_bh_H(c2, 1.6, &dH);
    assert_true(fabs(dH * VC_FEM_MU0 - 1.0) < 1e-12);
    vc_fem_bh_free(&c2);
    vc_fem_bh_free(&c);
}

/* nu(b) and d nu / d b against central differences (relative 1e-6: the step
 * 1e-6 b gives truncation ~1e-12 and rounding ~1e-10 relative), energy' = H,
 * and the inverse B(H). */
static void test_derivatives_and_inverse(void **state)
{
    (void)state;
    vc_fem_bh *c = NULL;
    vc_error err;
    assert_int_equal(vc_fem_bh_new(H1010, B1010, N1010, "1010", &c, &err), VC_OK);
    const double Bs[] = {0.05, 0.3, 0.9, 1.4, 1.9, 2.3, 2.6, 3.2};
    for (size_t i = 0; i < sizeof Bs / sizeof Bs[0]; i++) {
        double b = Bs[i] * Bs[i], h = 1e-6 * b, dnu;
        double nu = vc_fem_bh_nu(c, b, &dnu);
        assert_true(fabs(nu * Bs[i] - vc_fem_bh_H(c, Bs[i], NULL)) < 1e-9 * nu * Bs[i]);
        double fd = (vc_fem_bh_nu(c, b + h, NULL) - vc_fem_bh_nu(c, b - h, NULL)) / (2 * h);
        assert_true(fabs(fd - dnu) <= 1e-5 * fabs(dnu) + 1e-9 * nu / b);
        /* convexity: the Jacobian eigenvalue along B, nu + 2 b nu', is dH/dB > 0 */
        double dH;
        vc_fem_bh_H(c, Bs[i], &dH);
        assert_true(fabs(nu + 2 * b * dnu - dH) < 1e-8 * dH);
        double hb = 1e-6;
        double we = (vc_fem_bh_energy(c, Bs[i] + hb) - vc_fem_bh_energy(c, Bs[i] - hb)) / (2 * hb);
        assert_true(fabs(we - vc_fem_bh_H(c, Bs[i], NULL)) < 1e-5 * vc_fem_bh_H(c, Bs[i], NULL));
        double H = vc_fem_bh_H(c, Bs[i], NULL);
        assert_true(fabs(vc_fem_bh_B(c, H) - Bs[i]) < 1e-12);
    }
    double dnu0;
    assert_true(fabs(vc_fem_bh_nu(c, 0.0, &dnu0) - 238.7 / 0.2503) < 0.3 * 238.7 / 0.2503);
    vc_fem_bh_free(&c);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_interpolates_table_and_is_monotone),
        cmocka_unit_test(test_rejects_bad_tables),
        cmocka_unit_test(test_extrapolation_slope_tends_to_mu0),
        cmocka_unit_test(test_derivatives_and_inverse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
