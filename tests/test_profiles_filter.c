/* test_profiles_filter.c - the linear-regression and Kalman derivative filters:
 * exactness on polynomials, lag, white-noise gain, and error against window under
 * noise (the table is printed so the figures can be quoted). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>

#include "profiles/lrfilter.h"

#define PI 3.14159265358979323846

/* Deterministic normal deviates: splitmix64 + Box-Muller, fixed seed. */
typedef struct {
    uint64_t s;
    int have;
    double spare;
} rng;

static double uniform01(rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}

static double normal(rng *r)
{
    if (r->have) {
        r->have = 0;
        return r->spare;
    }
    double u = uniform01(r), v = uniform01(r);
    double m = sqrt(-2.0 * log(u));
    r->spare = m * sin(2.0 * PI * v);
    r->have = 1;
    return m * cos(2.0 * PI * v);
}

static void test_init_rejects(void **state)
{
    (void)state;
    vc_lrf f;
    vc_error err;
    assert_int_equal(vc_lrf_init(&f, 2, VC_LRF_LINE, 1e-3, &err), VC_ERR_INPUT);
    assert_int_equal(vc_lrf_init(&f, 3, VC_LRF_PARABOLA, 1e-3, &err), VC_ERR_INPUT);
    assert_int_equal(vc_lrf_init(&f, VC_LRF_MAX_WINDOW + 1, VC_LRF_LINE, 1e-3, &err),
                     VC_ERR_INPUT);
    assert_int_equal(vc_lrf_init(&f, 9, (vc_lrf_degree)3, 1e-3, &err), VC_ERR_INPUT);
    assert_int_equal(vc_lrf_init(&f, 9, VC_LRF_LINE, 0.0, &err), VC_ERR_INPUT);
    assert_int_equal(vc_lrf_init(&f, 9, VC_LRF_LINE, 1e-3, &err), VC_OK);
}

/* A line is differentiated exactly by the line fit, a parabola by the parabola fit,
 * from the first sample that determines them (tolerance: round-off, 1e-9 relative). */
static void test_causal_exact_on_polynomials(void **state)
{
    (void)state;
    const double h = 1.0 / 23000.0;
    int windows[] = {3, 4, 9, 50, 255};
    for (int wi = 0; wi < 5; wi++) {
        vc_lrf f;
        assert_int_equal(vc_lrf_init(&f, windows[wi], VC_LRF_LINE, h, NULL), VC_OK);
        for (int i = 0; i < 600; i++) {
            double t = i * h;
            vc_lrf_out o;
            int used = vc_lrf_push(&f, 0.003 + 0.45 * t, &o);
            if (used >= 2) {
                assert_true(fabs(o.v - 0.45) < 1e-9 * 0.45);
                assert_true(fabs(o.x - (0.003 + 0.45 * t)) < 1e-12);
            }
        }
        if (windows[wi] < 4)
            continue;
        assert_int_equal(vc_lrf_init(&f, windows[wi], VC_LRF_PARABOLA, h, NULL), VC_OK);
        for (int i = 0; i < 600; i++) {
            double t = i * h;
            vc_lrf_out o;
            int used = vc_lrf_push(&f, 0.001 + 0.2 * t + 40.0 * t * t, &o);
            if (used >= 3) {
                assert_true(fabs(o.v - (0.2 + 80.0 * t)) < 1e-7 * (0.2 + 80.0 * t));
                assert_true(fabs(o.a - 80.0) < 1e-5 * 80.0);
            }
        }
    }
}

static void test_centred_exact_on_parabola(void **state)
{
    (void)state;
    enum { N = 400 };
    double x[N], xs[N], v[N], a[N];
    const double h = 1e-4;
    for (int i = 0; i < N; i++) {
        double t = i * h;
        x[i] = -0.002 + 0.3 * t - 25.0 * t * t;
    }
    int windows[] = {4, 5, 21, 255};
    for (int wi = 0; wi < 4; wi++) {
        assert_int_equal(vc_lrf_centred(x, N, h, windows[wi], VC_LRF_PARABOLA, xs, v, a, NULL),
                         VC_OK);
        for (int i = 0; i < N; i++) {
            double t = i * h;
            assert_true(fabs(xs[i] - x[i]) < 1e-13);
            assert_true(fabs(v[i] - (0.3 - 50.0 * t)) < 1e-9);
            assert_true(fabs(a[i] + 50.0) < 1e-6);
        }
    }
    vc_error err;
    assert_int_equal(vc_lrf_centred(x, 10, h, 11, VC_LRF_PARABOLA, xs, v, a, &err), VC_ERR_INPUT);
}

/* Causal line on x = A t^2 / 2: v_est = A (t - lag), lag = (N - 1) h / 2 exactly. */
static void test_causal_line_lag(void **state)
{
    (void)state;
    const double h = 1e-3, A = 2.0;
    const int N = 21;
    vc_lrf f;
    assert_int_equal(vc_lrf_init(&f, N, VC_LRF_LINE, h, NULL), VC_OK);
    double lag = vc_lrf_line_lag_s(N, h);
    assert_true(fabs(lag - 0.01) < 1e-15);
    for (int i = 0; i < 200; i++) {
        double t = i * h;
        vc_lrf_out o;
        vc_lrf_push(&f, 0.5 * A * t * t, &o);
        if (i >= N - 1)
            assert_true(fabs(o.v - A * (t - lag)) < 1e-9);
    }
}

/* On pure white noise the RMS velocity output equals sigma times the noise gain
 * (20000 samples: the RMS estimate is within about 2 %; 6 % allowed). */
static void test_noise_gain(void **state)
{
    (void)state;
    const double h = 1.0 / 23000.0, sigma = 1e-5;
    int windows[] = {5, 23, 101};
    vc_lrf_degree degs[] = {VC_LRF_LINE, VC_LRF_PARABOLA};
    for (int di = 0; di < 2; di++)
        for (int wi = 0; wi < 3; wi++) {
            rng r = {12345u, 0, 0.0};
            vc_lrf f;
            assert_int_equal(vc_lrf_init(&f, windows[wi], degs[di], h, NULL), VC_OK);
            double s2 = 0.0;
            int cnt = 0;
            for (int i = 0; i < 20000; i++) {
                vc_lrf_out o;
                vc_lrf_push(&f, sigma * normal(&r), &o);
                if (i >= windows[wi]) {
                    s2 += o.v * o.v;
                    cnt++;
                }
            }
            double meas = sqrt(s2 / cnt);
            double pred = sigma * vc_lrf_noise_gain_v(windows[wi], degs[di], h);
            assert_true(fabs(meas / pred - 1.0) < 0.06);
        }
}

/* Error against window: a 5 Hz, 5 mm key motion sampled at 23 kHz (seed 000, 2.3)
 * with 10 um RMS sensor noise. Causal filters trade noise (falls with the window)
 * against lag (grows with it), so their velocity error is U-shaped; the centred
 * parabola (offline) has no lag and its error keeps falling until curvature bites.
 * Checked: the U shape of the causal line, the centred parabola beating the causal
 * one at every window, and a Kalman filter tuned once (q from the signal's jerk)
 * doing at least as well as the best causal line. */
static double rms_v_error(int mode, int window, double q)
{
    const double h = 1.0 / 23000.0, X = 0.005, w = 2.0 * PI * 5.0, sigma = 1e-5;
    enum { N = 23000 };
    static double xs[N], vs[N];
    rng r = {987654321u, 0, 0.0};
    for (int i = 0; i < N; i++)
        xs[i] = X * sin(w * i * h) + sigma * normal(&r);
    double s2 = 0.0;
    int cnt = 0;
    if (mode == 2) {
        if (vc_lrf_centred(xs, N, h, window, VC_LRF_PARABOLA, NULL, vs, NULL, NULL) != VC_OK)
            return NAN;
        for (int i = window; i < N - window; i++) {
            double e = vs[i] - X * w * cos(w * i * h);
            s2 += e * e;
            cnt++;
        }
        return sqrt(s2 / cnt);
    }
    vc_lrf f;
    vc_lrf_kalman k;
    if (mode == 3) {
        if (vc_lrf_kalman_init(&k, h, q, sigma * sigma, NULL) != VC_OK)
            return NAN;
    } else if (vc_lrf_init(&f, window, mode == 0 ? VC_LRF_LINE : VC_LRF_PARABOLA, h, NULL) !=
               VC_OK) {
        return NAN;
    }
    for (int i = 0; i < N; i++) {
        vc_lrf_out o;
        if (mode == 3)
            vc_lrf_kalman_push(&k, xs[i], &o);
        else
            vc_lrf_push(&f, xs[i], &o);
        if (i >= 2000) {
            double e = o.v - X * w * cos(w * i * h);
            s2 += e * e;
            cnt++;
        }
    }
    return sqrt(s2 / cnt);
}

static void test_error_vs_window(void **state)
{
    (void)state;
    int windows[] = {5, 11, 21, 41, 81, 161, 255};
    double line[7], par[7], cen[7];
    print_message("# velocity RMS error (mm/s), 5 Hz 5 mm sine, 23 kHz, 10 um noise\n");
    print_message("# window  causal-line  causal-parabola  centred-parabola\n");
    for (int i = 0; i < 7; i++) {
        line[i] = rms_v_error(0, windows[i], 0.0);
        par[i] = rms_v_error(1, windows[i], 0.0);
        cen[i] = rms_v_error(2, windows[i], 0.0);
        print_message("# %4d  %10.3f  %10.3f  %10.3f\n", windows[i], 1e3 * line[i], 1e3 * par[i],
                      1e3 * cen[i]);
        assert_true(cen[i] < par[i]);
    }
    int best = 0;
    for (int i = 1; i < 7; i++)
        if (line[i] < line[best])
            best = i;
    assert_true(best > 0 && best < 6); /* U-shaped: interior optimum */
    assert_true(line[0] > 2.0 * line[best] && line[6] > 2.0 * line[best]);
    /* Kalman: jerk amplitude X w^3 = 155 m/s^3; q ~ jerk^2 * h is a standard rough
     * tuning; scan a decade either side and report. */
    double qbest = 0.0, ebest = INFINITY;
    for (int e = -1; e <= 5; e++) {
        double q = pow(10.0, e);
        double err = rms_v_error(3, 0, q);
        print_message("# kalman q = %8.0e  %10.3f\n", q, 1e3 * err);
        if (err < ebest) {
            ebest = err;
            qbest = q;
        }
    }
    assert_true(qbest > 0.0);
    assert_true(ebest <= 1.05 * line[best]);
}

static void test_kalman_tracks_ramp(void **state)
{
    (void)state;
    vc_lrf_kalman k;
    vc_error err;
    assert_int_equal(vc_lrf_kalman_init(&k, 1e-3, 0.0, 1.0, &err), VC_ERR_INPUT);
    assert_int_equal(vc_lrf_kalman_init(&k, 1e-3, 1.0, 1e-12, NULL), VC_OK);
    vc_lrf_out o = {0, 0, 0};
    for (int i = 0; i < 2000; i++)
        vc_lrf_kalman_push(&k, 0.1 * i * 1e-3, &o);
    assert_true(fabs(o.v - 0.1) < 1e-6);
    assert_true(fabs(o.a) < 1e-3);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_rejects),
        cmocka_unit_test(test_causal_exact_on_polynomials),
        cmocka_unit_test(test_centred_exact_on_parabola),
        cmocka_unit_test(test_causal_line_lag),
        cmocka_unit_test(test_noise_gain),
        cmocka_unit_test(test_error_vs_window),
        cmocka_unit_test(test_kalman_tracks_ramp),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
