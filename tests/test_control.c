/* test_control.c - the firmware loop (firmware/vc_fw.h) piece by piece: its regression
 * and Kalman filters against profiles/lrfilter on the same samples, the Hall pair
 * chain (eq. 2) through the ADC, the force target (eq. 8), both discretisations of
 * eq. 9, the current clamp, saturation and dead-time compensation; and the host
 * side (control.h) from the default design. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "control/control.h"
#include "firmware/vc_fw.h"
#include "core/design.h"
#include "profiles/lrfilter.h"

static double xsig(double t) { return 2e-3 * sin(40.0 * t) + 1e-3 * t + 3e-4 * cos(300.0 * t); }

static void base_params(vc_fw_params *p, int filter, int degree, int window)
{
    memset(p, 0, sizeof *p);
    p->kf_N_per_A = 35;
    p->r_ohm = 10;
    p->l_H = 10e-3;
    p->mass_kg = 0.05;
    p->g_m_per_s2 = 9.80665;
    p->supply_V = 15;
    p->current_max_A = 2;
    p->sample_period_s = 1.0 / 23e3;
    p->update_period_s = 1e-3;
    p->window = window;
    p->filter = filter;
    assert_int_equal(vc_fw_lr_weights(window, degree, p->sample_period_s, p->lr_wx, p->lr_wv,
                                      p->lr_wa), 0);
    vc_fw_kalman_matrices(p->sample_period_s, 1e6, p->kal_F, p->kal_Q);
    p->kal_r_m2 = 1e-10;
    p->law = VC_FW_LAW_ZOH;
    p->zoh_E = exp(-p->update_period_s * p->r_ohm / p->l_H);
}

/* The firmware regression (precomputed weights, newest-sample reference) and
 * lrfilter's causal fit (moment sums, oldest-sample reference) are the same least
 * squares: once the window is full they agree to round-off, 1e-9 of the signal's
 * scale for x, v and a (the two sum in different orders), for a line and a parabola
 * and windows 5..101. The Kalman filters run the same recursion: 1e-9 too. */
static void test_filters_match_lrfilter(void **state)
{
    (void)state;
    int windows[] = {5, 23, 101};
    for (int wi = 0; wi < 3; wi++)
        for (int degree = 1; degree <= 2; degree++) {
            int w = windows[wi];
            vc_fw_params p;
            base_params(&p, VC_FW_FILTER_LR, degree, w);
            vc_fw fw;
            vc_fw_init(&fw, &p);
            vc_lrf lf;
            assert_int_equal(vc_lrf_init(&lf, w, (vc_lrf_degree)degree, p.sample_period_s, NULL), VC_OK);
            double ex = 0, ev = 0, ea = 0, sv = 0, sa = 0;
            for (int k = 0; k < 3000; k++) {
                double t = k * p.sample_period_s, x = xsig(t);
                vc_fw_sample_position(&fw, x);
                vc_lrf_out o;
                vc_lrf_push(&lf, x, &o);
                if (k < w)
                    continue;
                double fx, fv, fa;
                vc_fw_kinematics(&fw, &fx, &fv, &fa);
                ex = fmax(ex, fabs(fx - o.x));
                ev = fmax(ev, fabs(fv - o.v));
                ea = fmax(ea, fabs(fa - o.a));
                sv = fmax(sv, fabs(o.v));
                sa = fmax(sa, fabs(o.a));
            }
            assert_true(ex < 1e-9 * 2e-3);
            assert_true(ev < 1e-9 * sv);
            assert_true(degree == 1 ? ea == 0 : ea < 1e-9 * sa);
        }
    vc_fw_params p;
    base_params(&p, VC_FW_FILTER_KALMAN, 2, 5);
    vc_fw fw;
    vc_fw_init(&fw, &p);
    vc_lrf_kalman k;
    assert_int_equal(vc_lrf_kalman_init(&k, p.sample_period_s, 1e6, p.kal_r_m2, NULL), VC_OK);
    double ev = 0, sv = 0;
    for (int i = 0; i < 3000; i++) {
        double x = xsig(i * p.sample_period_s);
        vc_fw_sample_position(&fw, x);
        vc_lrf_out o;
        vc_lrf_kalman_push(&k, x, &o);
        double fx, fv, fa;
        vc_fw_kinematics(&fw, &fx, &fv, &fa);
        assert_true(fabs(fx - o.x) <= 1e-9 * 2e-3);
        ev = fmax(ev, fabs(fv - o.v));
        sv = fmax(sv, fabs(o.v));
    }
    assert_true(ev <= 1e-9 * sv);
    /* bad windows */
    vc_fw_real w[VC_FW_MAX_WINDOW];
    assert_int_equal(vc_fw_lr_weights(3, 2, 1e-3, w, w, w), -1);
    assert_int_equal(vc_fw_lr_weights(VC_FW_MAX_WINDOW + 1, 1, 1e-3, w, w, w), -1);
    assert_int_equal(vc_fw_lr_weights(10, 3, 1e-3, w, w, w), -1);
}

/* Hall pair (eq. 2) with the calibration vc_ctl_from_design writes: the ADC counts of
 * U_front = Vfs (1/2 + x/range), U_rear = Vfs (1/2 - x/range) give back x within the
 * quantisation, range / 2^bits (one count of each sensor moves x by at most
 * range / 2^(bits+1) near the centre). */
static void test_hall_chain(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    vc_ctl_opts o;
    vc_ctl_opts_default(&o);
    vc_fw_params fw;
    vc_tran_params pl;
    assert_int_equal(vc_ctl_from_design(&df->d, &o, &fw, &pl, &err), VC_OK);
    double vfs = pl.adc_fullscale_V, lsb = fw.adc_lsb_V, range = pl.range_m;
    double worst = 0;
    for (double x = -5e-3; x <= 5e-3; x += 1.7e-6) {
        int cf = (int)floor(vfs * (0.5 + x / range) / lsb), cr = (int)floor(vfs * (0.5 - x / range) / lsb);
        double xm = vc_fw_hall_position(&fw, cf, cr);
        worst = fmax(worst, fabs(xm - x));
    }
    print_message("Hall pair, 12-bit ADC over %.3g mm: worst position error %.3g um\n",
                  range * 1e3, worst * 1e6);
    assert_true(worst <= range / ldexp(1.0, pl.adc_bits));
    /* the design's values reach the loop */
    assert_int_equal(fw.window, df->d.control.filter_window);
    assert_true(fabs(fw.update_period_s * df->d.control.update_rate_Hz - 1) < 1e-15);
    assert_true(fabs(fw.supply_V - df->d.drive.supply_V) < 1e-15);
    /* a [control] override reaches the controller and not the plant */
    vc_design_free(&df);
    const char *sets[] = {"control.r=12.6 ohm", "plant.kf=35.72 N/A"};
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 2, &df, &err), VC_OK);
    assert_int_equal(vc_ctl_from_design(&df->d, &o, &fw, &pl, &err), VC_OK);
    assert_true(fw.r_ohm == 12.6 && pl.r_ref_ohm != 12.6);
    assert_true(pl.kf_N_per_A == 35.72 && fw.kf_N_per_A != 35.72);
    vc_design_free(&df);
}

static double fmod_const(double t, double x, double v, double a, void *user)
{
    (void)t;
    (void)x;
    (void)v;
    (void)a;
    return *(const double *)user;
}

/* One update by hand: F_act = F_mod - m (a + g) (eq. 8), i_ref = F_act / Kf, and
 * eq. 9 - with constant position, v = a = 0 exactly, so the law's terms are plain:
 * EQ9 gives V = R i + L (i - i_prev)/T, ZOH gives V = R (i - E i_prev)/(1 - E);
 * the clamp holds i_ref at the drive's current, the command saturates at +-1 and the
 * dead-time compensation adds sign(i_ref) 2 t_d f. */
static void test_law(void **state)
{
    (void)state;
    for (int law = 0; law < 2; law++) {
        vc_fw_params p;
        base_params(&p, VC_FW_FILTER_LR, 2, 23);
        p.law = law;
        vc_fw s;
        vc_fw_init(&s, &p);
        for (int k = 0; k < 30; k++)
            vc_fw_sample_position(&s, 2e-3);
        double F = 10.0;
        vc_fw_out o1, o2;
        vc_fw_update(&s, 0.0, fmod_const, &F, &o1);
        double i1 = (10.0 - p.mass_kg * p.g_m_per_s2) / p.kf_N_per_A;
        assert_true(fabs(o1.i_ref_A - i1) < 1e-15);
        assert_true(fabs(o1.V_ref_V - p.r_ohm * i1) < 1e-12); /* first update: no step */
        F = 20.0;
        vc_fw_update(&s, 1e-3, fmod_const, &F, &o2);
        double i2 = (20.0 - p.mass_kg * p.g_m_per_s2) / p.kf_N_per_A;
        double V = law == VC_FW_LAW_EQ9 ? p.r_ohm * i2 + p.l_H * (i2 - i1) / p.update_period_s
                                        : p.r_ohm * (i2 - p.zoh_E * i1) / (1 - p.zoh_E);
        assert_true(fabs(o2.V_ref_V - V) < 1e-12 * fabs(V));
        assert_true(fabs(o2.u - V / p.supply_V) < 1e-15);
        /* clamp and saturation */
        F = 500.0;
        vc_fw_update(&s, 2e-3, fmod_const, &F, &o2);
        assert_true(o2.i_ref_A == p.current_max_A);
        assert_true(o2.saturated && o2.u == 1.0);
        F = -500.0;
        vc_fw_update(&s, 3e-3, fmod_const, &F, &o2);
        assert_true(o2.i_ref_A == -p.current_max_A && o2.u == -1.0);
    }
    vc_fw_params p;
    base_params(&p, VC_FW_FILTER_LR, 2, 23);
    p.dead_comp = 0.02;
    vc_fw s;
    vc_fw_init(&s, &p);
    vc_fw_sample_position(&s, 0);
    double F = 5.0;
    vc_fw_out o;
    vc_fw_update(&s, 0.0, fmod_const, &F, &o);
    assert_true(fabs(o.u - (o.V_ref_V / p.supply_V + 0.02)) < 1e-15);
    F = -5.0;
    vc_fw_update(&s, 1e-3, fmod_const, &F, &o);
    assert_true(fabs(o.u - (o.V_ref_V / p.supply_V - 0.02)) < 1e-15);
}

/* The ZOH discretisation tends to eq. 9 as T R / L -> 0 (their difference is
 * O(T R / L) relative in the L di/dt term). */
static void test_zoh_limit(void **state)
{
    (void)state;
    double R = 10, L = 10e-3, i0 = 0.2, i1 = 0.5;
    double prev = INFINITY;
    for (double T = 1e-3; T >= 1e-6; T /= 10) {
        double E = exp(-T * R / L);
        double zoh = R * (i1 - E * i0) / (1 - E), eq9 = R * i1 + L * (i1 - i0) / T;
        double rel = fabs(zoh - eq9) / fabs(eq9);
        assert_true(rel < prev);
        assert_true(rel < T * R / L);
        prev = rel;
    }
}

/* F_mod of the passivity observer test: a constant force (user: the force, N). */
static vc_fw_real const_fmod(vc_fw_real t, vc_fw_real x, vc_fw_real v, vc_fw_real a, void *user)
{
    (void)t;
    (void)x;
    (void)v;
    (void)a;
    return (vc_fw_real)*(const double *)user;
}

/* Runs 50 updates of a key moving at a constant 0.05 m/s (exact samples, the parabola
 * filter is exact on a ramp) against a constant F_mod, no coil mass; returns the key's
 * work on the device summed from the outputs, the mean force of each update's hold (the
 * half-sum of two commands) times the displacement, and the last update's F_act. */
static double po_run(double F_mod, double cap, double *F_last, double *F_min, double *F_max)
{
    vc_fw_params p;
    base_params(&p, VC_FW_FILTER_LR, 2, 23);
    p.mass_kg = 0;
    p.current_max_A = 100;
    p.po_damping_max_N_s_per_m = cap;
    vc_fw fw;
    vc_fw_init(&fw, &p);
    const double v = 0.05, h = p.sample_period_s;
    double W = 0, F_prev = 0, x_prev = 0;
    *F_min = HUGE_VAL;
    *F_max = -HUGE_VAL;
    for (int k = 0, n = 0; k < 50; k++) {
        for (; n < 23 * (k + 1); n++)
            vc_fw_sample_position(&fw, 1e-3 + v * h * n);
        vc_fw_out o;
        vc_fw_update(&fw, h * (n - 1), const_fmod, &F_mod, &o);
        double F = o.i_ref_A * p.kf_N_per_A;
        if (k > 0)
            W += 0.5 * (F_prev + F) * (o.x_m - x_prev);
        F_prev = F;
        x_prev = o.x_m;
        *F_last = o.F_act_N;
        if (k > 0) {
            *F_min = fmin(*F_min, o.F_act_N);
            *F_max = fmax(*F_max, o.F_act_N);
        }
    }
    return W;
}

/* The passivity observer and controller (Hannaford & Ryu 2002; docs/haptic.md, section
 * 3): a constant force pushing the key along its motion (-1 N: the device gives the key
 * c v T per update) is active without the controller, W = -49 c v T over 50 updates;
 * with an unbounded cap the controller pays each update's deficit back in the next, so
 * the run is passive to round-off; with a small cap b the command
 * is exactly F_mod + b v once the debt exists; a force resisting the motion (+1 N,
 * passive) is never touched, bit for bit the loop without the controller. */
static void test_passivity_observer(void **state)
{
    (void)state;
    const double c = 1.0, vT = 0.05 * 1e-3;
    double Fl, Fmin, Fmax;
    double W0 = po_run(-c, 0, &Fl, &Fmin, &Fmax);
    print_message("controller off: W %.6g c v T\n", W0 / (c * vT));
    assert_true(fabs(W0 / (-49 * c * vT) - 1) < 1e-6);
    double Wu = po_run(-c, 1e9, &Fl, &Fmin, &Fmax);
    print_message("unbounded cap: W %.6g c v T, F_act %.4g..%.4g N\n", Wu / (c * vT), Fmin, Fmax);
    assert_true(Wu > -1e-6 * c * vT); /* passive to round-off */
    double b = 4.0; /* N s/m: 0.2 N at 0.05 m/s, less than the 1 N it has to pay back */
    double Wb = po_run(-c, b, &Fl, &Fmin, &Fmax);
    print_message("cap %g N s/m: W %.6g c v T, F_act %.9g..%.9g N\n", b, Wb / (c * vT), Fmin, Fmax);
    assert_true(fabs(Fmin - (-c + b * 0.05)) < 1e-9 && fabs(Fmax - (-c + b * 0.05)) < 1e-9);
    /* the first hold ramps from -c to -c + b v, the 48 after it carry -c + b v */
    double Fb = -c + b * 0.05;
    assert_true(fabs(Wb / ((0.5 * (-c + Fb) + 48 * Fb) * vT) - 1) < 1e-6);
    double Fon, Foff;
    po_run(c, 1e9, &Fon, &Fmin, &Fmax);
    po_run(c, 0, &Foff, &Fmin, &Fmax);
    assert_true(Fon == Foff && Fon == c);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filters_match_lrfilter),
        cmocka_unit_test(test_hall_chain),
        cmocka_unit_test(test_law),
        cmocka_unit_test(test_zoh_limit),
        cmocka_unit_test(test_passivity_observer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
