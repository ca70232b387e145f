/* test_transient.c - the plant and loop of transient.h: the exact RL step against its
 * closed form and the ODE, the energy balance, exact tracking of a perfect model apart
 * from the update delay, the steady-state force error of an R / Kf mismatch, the
 * thermal time constant and R following the copper temperature, and the checks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/vc_fw.h"
#include "core/consts.h"
#include "transient/transient.h"
#include "tran_testutil.h"

/* A profile on t = 0..T (step dt) with x = x0 + v t and the force F(t). */
typedef double (*force_fn)(double t);

static vc_profile *linear_profile(double T, double dt, double x0, double v, force_fn F)
{
    int n = (int)floor(T / dt + 0.5) + 1;
    vc_profile *p = NULL;
    vc_error err;
    assert_int_equal(vc_profile_new(n, 0.0, dt, &p, &err), VC_OK);
    for (int k = 0; k < n; k++) {
        double t = p->t_s[k];
        p->x_m[k] = x0 + v * t;
        p->v_m_per_s[k] = v;
        p->a_m_per_s2[k] = 0;
        p->F_N[k] = F(t);
    }
    return p;
}

static double F_wavy(double t)
{
    double u = (t - 0.05) / 0.004;
    return 5.0 + 4.0 * sin(2 * VC_PI * 20 * t) + 6.0 * exp(-u * u);
}

static double F_const(double t)
{
    (void)t;
    return 20.0;
}

/* The shared plant and identical controller (tran_testutil.h: R 10 ohm, L 10 mH, Kf
 * 35 N/A, 50 g, ideal noiseless sensors, no dead time, constant R), 100 us update delay. */
static void perfect(vc_tran_params *p, vc_fw_params *fw)
{
    vc_test_tran_perfect(p, fw);
    p->delay_s = 100e-6;
}

/* 1. The RL step: constant voltage against i = V/R + (i0 - V/R) e^{-t/tau} over
 * h/tau from 1e-4 to 10 (1e-13 relative: a few ulps of the exponential); with a
 * linear back-EMF, against the convolution integral (1e-12 of the terms' size),
 * and (a) two half steps equal one step (semigroup, 1e-13), (b) the
 * ODE holds at the end point (centred difference, 1e-7 relative: the difference's
 * truncation), (c) the integrals equal Simpson sums of the closed form (1e-11). */
static void test_rl_step_closed_form(void **state)
{
    (void)state;
    double R = 10.78, L = 10.64e-3, tau = L / R, V = 7.5, i0 = -0.3;
    for (double x = 1e-4; x <= 10.0; x *= 3.0) {
        double h = x * tau;
        double ref = V / R + (i0 - V / R) * exp(-h / tau);
        double got = vc_tran_rl_step(i0, h, V, R, L, 0, 0, 0, NULL);
        assert_true(fabs(got - ref) <= 1e-13 * fabs(ref) + 1e-16);
    }
    double kf = 35.72, v0 = 0.3, s = -40.0, h = 2e-4;
    /* with the back-EMF ramp, against the convolution form of the solution (derived
     * apart from the code's): i(h) = i0 E + (V - Kf v0)(1 - E)/R - Kf s (h - tau (1 - E))/R,
     * E = e^{-h/tau}, from int_0^h t e^{-(h - t)/tau} dt = tau h - tau^2 (1 - E) */
    for (double x = 1e-3; x <= 10.0; x *= 3.0) {
        double hh = x * tau, E = exp(-x);
        double ref = i0 * E + (V - kf * v0) * (1 - E) / R - kf * s * (hh - tau * (1 - E)) / R;
        double got = vc_tran_rl_step(i0, hh, V, R, L, kf, v0, s, NULL);
        assert_true(fabs(got - ref) <= 1e-12 * (fabs(i0) + fabs(V - kf * v0) / R + fabs(kf * s * hh) / R));
    }
    double one = vc_tran_rl_step(i0, h, V, R, L, kf, v0, s, NULL);
    double half = vc_tran_rl_step(i0, h / 2, V, R, L, kf, v0, s, NULL);
    double two = vc_tran_rl_step(half, h / 2, V, R, L, kf, v0 + s * h / 2, s, NULL);
    assert_true(fabs(one - two) < 1e-13 * fabs(one));
    double d = 1e-7;
    double ip = vc_tran_rl_step(i0, h + d, V, R, L, kf, v0, s, NULL);
    double im = vc_tran_rl_step(i0, h - d, V, R, L, kf, v0, s, NULL);
    double didt = (ip - im) / (2 * d), rhs = (V - R * one - kf * (v0 + s * h)) / L;
    assert_true(fabs(didt - rhs) < 1e-7 * fabs(rhs));
    double ints[3];
    vc_tran_rl_step(i0, h, V, R, L, kf, v0, s, ints);
    enum { M = 2000 };
    double si = 0, si2 = 0, sti = 0;
    for (int k = 0; k <= M; k++) {
        double t = h * k / M, w = (k == 0 || k == M) ? 1 : (k % 2 ? 4 : 2);
        double i = vc_tran_rl_step(i0, t, V, R, L, kf, v0, s, NULL);
        si += w * i;
        si2 += w * i * i;
        sti += w * t * i;
    }
    si *= h / (3 * M);
    si2 *= h / (3 * M);
    sti *= h / (3 * M);
    assert_true(fabs(ints[0] - si) < 1e-11 * fabs(si));
    assert_true(fabs(ints[1] - si2) < 1e-11 * fabs(si2));
    assert_true(fabs(ints[2] - sti) < 1e-11 * fabs(sti));
}

static double F_strike(double t)
{
    double u = (t - 0.03) / 0.003;
    return 3.0 + 30.0 * exp(-u * u);
}

/* A 60 ms press-and-release cycle (5 mm) with a strike force: motion and force both
 * vary, so every energy term is exercised. */
static vc_profile *cycle_profile(void)
{
    vc_profile *prof = NULL;
    vc_error err;
    int n = 601;
    assert_int_equal(vc_profile_new(n, 0.0, 1e-4, &prof, &err), VC_OK);
    for (int k = 0; k < n; k++) {
        double t = prof->t_s[k], w = 2 * VC_PI / 0.06;
        prof->x_m[k] = 2.5e-3 * (1 - cos(w * t));
        prof->v_m_per_s[k] = 2.5e-3 * w * sin(w * t);
        prof->a_m_per_s2[k] = 2.5e-3 * w * w * cos(w * t);
        prof->F_N[k] = F_strike(t);
    }
    return prof;
}

/* 2. Energy balance: int V i = int R i^2 + int Kf v i + [L i^2 / 2] over a whole run
 * with a moving coil, dead time, noise, ADC and a heating coil, averaged and switch-
 * resolved: every step is closed form, so the residual is round-off (1e-12 of the
 * energies moved). */
static void test_energy_balance(void **state)
{
    (void)state;
    vc_error err;
    vc_profile *prof = cycle_profile();
    for (int mode = 0; mode < 2; mode++) {
        vc_tran_params p;
        vc_fw_params fw;
        perfect(&p, &fw);
        p.pwm = mode ? VC_TRAN_SWITCHED : VC_TRAN_AVERAGED;
        p.dead_time_s = 1e-6;
        p.alpha_per_K = 0.00393;
        p.c_th_J_per_K = 0.05;
        p.adc_bits = 12;
        p.noise_m = 10e-6;
        p.r_ref_ohm = 12.6;
        vc_tran_result *r = NULL;
        assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
        double scale = r->E_in_J + r->E_joule_J + fabs(r->E_mech_J);
        double res = r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J;
        print_message("%s: E_in %.6g J, Joule %.6g J, mech %.6g J, mag %.3g J, residual %.2g J\n",
                      vc_tran_pwm_str(p.pwm), r->E_in_J, r->E_joule_J, r->E_mech_J, r->dE_mag_J,
                      res);
        assert_true(r->E_joule_J > 0 && fabs(r->E_mech_J) > 1e-4);
        assert_true(fabs(res) < 1e-12 * scale);
        vc_tran_result_free(&r);
        assert_null(r);
    }
    vc_profile_free(&prof);
}

/* 3. Perfect model, noiseless ideal sensors, constant coil speed (so the regression
 * recovers v exactly and a = 0), update period a multiple of the PWM period and delay
 * d = 2 PWM periods: the ZOH-exact law takes the coil to i_ref within one held period,
 * so the delivered force at t_j + d + T equals the target at update time t_j, to
 * round-off (1e-9 N) - the loop's only error is its delay. Checked once the start
 * has died out: at t0 the filter knows no velocity (its window is filled with the
 * first sample), the first commands miss the back-EMF, and the open-loop model
 * current forgets that error as exp(-t R/L), 1e-13 after 30 ms here. The force error
 * against the undelayed target is what the delay costs. */
static void test_perfect_tracking(void **state)
{
    (void)state;
    vc_error err;
    vc_profile *prof = linear_profile(0.1, 1e-4, 1e-3, 0.05, F_wavy);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    vc_tran_result *r = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    double T = fw.update_period_s, lag = p.delay_s + T, worst = 0;
    int checked = 0;
    for (int j = 30; j * T + lag <= 0.1 + 1e-12; j++) {
        int k = (int)floor((j * T + lag) / prof->dt_s + 0.5);
        double target = F_wavy(j * T) - p.mass_kg * p.g_m_per_s2;
        double e = fabs(r->F_del_N[k] - target);
        if (e > worst)
            worst = e;
        checked++;
    }
    print_message("perfect model: %d updates, |F(t_j + d + T) - F_target(t_j)| <= %.3g N; "
                  "error against the undelayed target %.3g N RMS\n",
                  checked, worst, r->force_rms_error_N);
    assert_true(checked > 60);
    assert_true(worst < 1e-9);
    assert_true(r->force_rms_error_N > 0.01); /* the delay is a real error */
    assert_int_equal(r->n_saturated, 0);
    vc_tran_result_free(&r);
    vc_profile_free(&prof);
}

/* 4. R and Kf mismatch (paper Table 2 and 3.1: controller R 10.78 ohm, Kf 32.7 N/A;
 * coil R 12.6 ohm, Kf 35.72 N/A) at constant force and speed: in steady state the law
 * applies V = R_c i_ref - Kf_c v with i_ref = (F - m g)/Kf_c (back-EMF -Kf v: v is along
 * the press, the force against it), the coil carries i = (V + Kf_p v)/R_p, so
 * F_del - F_target = Kf_p i - (F - m g). The run must settle
 * on that to 1e-9 relative (many L/R after the start). */
static void test_mismatch_steady_state(void **state)
{
    (void)state;
    vc_error err;
    for (int moving = 0; moving < 2; moving++) {
        double v = moving ? 0.05 : 0.0;
        vc_profile *prof = linear_profile(0.05, 1e-4, 1e-3, v, F_const);
        vc_tran_params p;
        vc_fw_params fw;
        perfect(&p, &fw);
        p.r_ref_ohm = 12.6;
        p.kf_N_per_A = 35.72;
        p.l_H = 10.64e-3;
        fw.r_ohm = 10.78;
        fw.kf_N_per_A = 32.7;
        fw.l_H = 10.32e-3;
        fw.zoh_E = exp(-fw.update_period_s * fw.r_ohm / fw.l_H);
        vc_tran_result *r = NULL;
        assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
        double g = p.g_m_per_s2, Fa = 20.0 - p.mass_kg * g;
        double i_ref = (20.0 - fw.mass_kg * g) / fw.kf_N_per_A;
        double V = fw.r_ohm * i_ref - fw.kf_N_per_A * v;
        double e_pred = p.kf_N_per_A * (V + p.kf_N_per_A * v) / p.r_ref_ohm - Fa;
        double e_sim = r->F_del_N[r->n - 1] - r->F_target_N[r->n - 1];
        print_message("mismatch, v = %g m/s: force error %.6g N (%.3g %% of %.4g N), formula %.6g N\n",
                      v, e_sim, 100 * e_sim / Fa, Fa, e_pred);
        assert_true(fabs(e_sim - e_pred) < 1e-9 * fabs(Fa));
        assert_true(fabs(e_pred) > 0.01 * Fa);
        if (!moving) /* v = 0: the ratio Kf_p R_c / (Kf_c R_p) - 1 = -6.5 % */
            assert_true(fabs(e_pred / Fa - (35.72 * 10.78 / (32.7 * 12.6) - 1)) < 1e-12);
        vc_tran_result_free(&r);
        vc_profile_free(&prof);
    }
}

/* 5. Thermal lump at constant current (alpha 0): T - T_amb = P R_th (1 - e^{-t/tau}),
 * tau = R_th C_th; checked at tau/2 and tau (1e-9 relative: the thermal step is exact
 * for constant power). With alpha > 0 the coil's R follows T and, the voltage being
 * fixed by the controller, the current falls as V / R(T) (5e-4: the current lags V/R
 * by L/R times its relative rate alpha dT/dt, about 2e-4 here). */
static void test_thermal(void **state)
{
    (void)state;
    vc_error err;
    vc_profile *prof = linear_profile(0.3, 1e-4, 1e-3, 0.0, F_const);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    p.r_th_K_per_W = 15;
    p.c_th_J_per_K = 0.02;
    double tau = p.r_th_K_per_W * p.c_th_J_per_K;
    vc_tran_result *r = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    double i = (20.0 - fw.mass_kg * p.g_m_per_s2) / fw.kf_N_per_A, P = p.r_ref_ohm * i * i;
    int kh = (int)floor(0.5 * tau / prof->dt_s + 0.5), kt = (int)floor(tau / prof->dt_s + 0.5);
    double rise_h = r->T_K[kh] - p.ambient_K, rise_t = r->T_K[kt] - p.ambient_K;
    print_message("thermal: tau %.3g s, rise at tau %.6g K (formula %.6g K)\n", tau, rise_t,
                  P * p.r_th_K_per_W * (1 - exp(-1.0)));
    assert_true(fabs(rise_h - P * p.r_th_K_per_W * (1 - exp(-0.5))) < 1e-9 * rise_h);
    assert_true(fabs(rise_t - P * p.r_th_K_per_W * (1 - exp(-1.0))) < 1e-9 * rise_t);
    assert_true(fabs(r->T_rise_K - rise_t) < 1e-6 * rise_t);
    vc_tran_result_free(&r);

    p.alpha_per_K = 0.00393;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    int k = r->n - 1;
    double Rk = p.r_ref_ohm * (1 + p.alpha_per_K * (r->T_K[k] - p.t_ref_K));
    double V = fw.r_ohm * i;
    assert_true(Rk > 1.05 * p.r_ref_ohm);
    assert_true(fabs(r->i_A[k] - V / Rk) < 5e-4 * fabs(V / Rk));
    vc_tran_result_free(&r);
    vc_profile_free(&prof);
}

/* 6. Checks: a limit just below a figure fails with its name; none set passes. */
static void test_checks(void **state)
{
    (void)state;
    vc_error err;
    vc_profile *prof = linear_profile(0.05, 1e-4, 1e-3, 0.05, F_wavy);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    vc_tran_result *r = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    vc_tran_limits lim;
    memset(&lim, 0, sizeof lim);
    vc_tran_check(r, &lim);
    assert_true(r->pass);
    assert_int_equal(r->n_failed, 0);
    lim.current_peak_A = 0.999 * r->i_peak_A;
    lim.j_rms_A_per_m2 = 0.999 * r->j_rms_A_per_m2;
    lim.latency_s = 1e-3;
    vc_tran_check(r, &lim);
    assert_false(r->pass);
    assert_int_equal(r->n_failed, 2);
    assert_string_equal(r->failed[0], "current_peak");
    assert_string_equal(r->failed[1], "j_rms");
    /* j = N i / A at the peak */
    assert_true(fabs(r->j_peak_A_per_m2 - p.turns * r->i_peak_A / p.bundle_area_m2) <
                1e-12 * r->j_peak_A_per_m2);
    vc_tran_result_free(&r);
    /* bad inputs are refused with a message */
    p.l_H = 0;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_ERR_INPUT);
    assert_null(r);
    assert_non_null(strstr(err.msg, "plant"));
    perfect(&p, &fw);
    p.delay_s = 0.5; /* 500 updates queued: beyond the command queue */
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "delay"));
    vc_tran_result_free(&r);
    /* 2.5e6 samples in one 25 ms PWM period: the event loop's cap (1e6 per period) is
     * reported, not left silently with the samples behind the plant */
    perfect(&p, &fw);
    p.pwm_frequency_Hz = 40;
    p.dead_time_s = 0;
    p.sample_rate_Hz = 1e8;
    p.update_rate_Hz = 1e3;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_ERR_INPUT);
    assert_null(r);
    assert_non_null(strstr(err.msg, "capped"));
    vc_profile_free(&prof);
}

/* 7. The switch-resolved bridge has the averaged one's mean: over a run the two
 * give the same mean current per sample interval (to 1e-3 of the RMS current: the
 * ripple averages out over each 100 us, two PWM periods), and the
 * switched current's peak sits above the averaged one by about the ripple
 * Vs T / (2 L) (1 - u^2) / 2 at most. */
static void test_switched_vs_averaged(void **state)
{
    (void)state;
    vc_error err;
    vc_profile *prof = linear_profile(0.05, 1e-4, 1e-3, 0.05, F_wavy);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    vc_tran_result *ra = NULL, *rs = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &ra, &err), VC_OK);
    p.pwm = VC_TRAN_SWITCHED;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &rs, &err), VC_OK);
    /* mean currents over each sample interval (V_R / R): the knots themselves fall on
     * the ripple's trough, the period start */
    double se = 0, sf = 0;
    for (int k = 0; k < ra->n - 1; k++) {
        double d = (rs->V_R_V[k] - ra->V_R_V[k]) / p.r_ref_ohm;
        se += d * d;
        sf += ra->V_R_V[k] * ra->V_R_V[k] / (p.r_ref_ohm * p.r_ref_ohm);
    }
    double ripple = p.supply_V / (p.pwm_frequency_Hz * 2 * p.l_H) * 0.5;
    print_message("switched vs averaged: mean current difference %.3g of RMS; i peak %.4g vs %.4g A "
                  "(ripple bound %.3g A)\n",
                  sqrt(se / sf), rs->i_peak_A, ra->i_peak_A, ripple);
    assert_true(sqrt(se / sf) < 1e-3);
    /* the force error sees the period mean, not the ripple's trough at the samples:
     * the two bridges' force errors agree to 2 % (1.165 vs 1.178 N; taken at the
     * trough, the switched one read 1.273 N, 8 % off) */
    print_message("force error RMS: switched %.4g N, averaged %.4g N\n", rs->force_rms_error_N,
                  ra->force_rms_error_N);
    assert_true(fabs(rs->force_rms_error_N - ra->force_rms_error_N) < 0.02 * ra->force_rms_error_N);
    assert_true(rs->i_peak_A >= ra->i_peak_A - 1e-9);
    assert_true(rs->i_peak_A <= ra->i_peak_A + ripple);
    vc_tran_result_free(&ra);
    vc_tran_result_free(&rs);
    vc_profile_free(&prof);
}

/* Kf over the stroke in the plant (a `fem --stroke` table, y = -x): held at x = 3 mm,
 * where the table gives 31.5 N/A against the controller's 35, the loop drives the
 * current to i_ref exactly (same R and L, v = 0), so the delivered force is 31.5/35 of
 * the target: error -10 % of F_act to round-off; a controller with the same table
 * (vc_fw_params.kfx) removes it. Moving through the table, the energy
 * balance still closes (the back-EMF and the force use the same Kf), and differs from
 * the constant-Kf run. A table whose positions do not increase is rejected. */
static void test_kf_table(void **state)
{
    (void)state;
    vc_error err;
    static const double ys[3] = {-6e-3, 0.0, 6e-3}, ks[3] = {28.0, 35.0, 28.0};
    vc_profile *prof = linear_profile(0.05, 1e-4, 3e-3, 0.0, F_const);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    p.kfx_n = 3;
    p.kfx_y_m = ys;
    p.kfx_N_per_A = ks;
    vc_tran_result *r = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    double Fa = 20.0 - p.mass_kg * p.g_m_per_s2;
    double e = r->F_del_N[r->n - 1] - r->F_target_N[r->n - 1];
    print_message("Kf(x) table, held at 3 mm: force error %.9g N of %.6g N (expected -10 %%)\n", e, Fa);
    assert_true(fabs(e - (31.5 / 35.0 - 1.0) * Fa) < 1e-9 * Fa);
    vc_tran_result_free(&r);
    /* the controller compensating with the same (uniform) table: no error left */
    fw.kfx_n = 3;
    fw.kfx_y0_m = ys[0];
    fw.kfx_dy_m = ys[1] - ys[0];
    for (int j = 0; j < 3; j++)
        fw.kfx_N_per_A[j] = ks[j];
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    e = r->F_del_N[r->n - 1] - r->F_target_N[r->n - 1];
    print_message("Kf(x) compensated: force error %.3g N\n", e);
    assert_true(fabs(e) < 1e-9 * Fa);
    vc_tran_result_free(&r);
    vc_profile_free(&prof);

    prof = cycle_profile();
    double mech[2];
    for (int table = 0; table < 2; table++) {
        perfect(&p, &fw);
        p.kfx_n = table ? 3 : 0;
        p.kfx_y_m = ys;
        p.kfx_N_per_A = ks;
        assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
        double scale = r->E_in_J + r->E_joule_J + fabs(r->E_mech_J);
        double res = r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J;
        assert_true(fabs(res) < 1e-12 * scale);
        mech[table] = r->E_mech_J;
        vc_tran_result_free(&r);
    }
    assert_true(fabs(mech[1] - mech[0]) > 0.02 * fabs(mech[0]));
    static const double bad[3] = {-6e-3, 6e-3, 0.0};
    p.kfx_y_m = bad;
    p.kfx_n = 3;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "Kf(x) table point 3"));
    vc_profile_free(&prof);
}

/* The plant's Kf(x, i) table (vc_tran_lxi.kf_N_per_A). (1) A table whose rows do not
 * depend on i (each row the Kf(x) table's value at its position) gives the Kf(x) table's
 * run bit for bit, averaged and switch-resolved, moving through the table. (2) With
 * Kf(y, i) = Kf(y) (1 + c i / 3 A), linear in i and so bilinear-exact: held at 3 mm the
 * delivered force is 31.5 (1 + c i) i at the current the run reaches (to round-off), the
 * energy balance closes to round-off on the moving cycle with that table (the force and
 * the back-EMF hold the same Kf), and its mechanical work differs from the Kf(x) run's by
 * the table's amount. (3) A non-positive entry is refused. */
static void test_kf_xi_table(void **state)
{
    (void)state;
    vc_error err;
    static const double ys[3] = {-6e-3, 0.0, 6e-3}, ks[3] = {28.0, 35.0, 28.0};
    static const double is[3] = {-3.0, 0.0, 3.0};
    const double c = 0.05;
    double flat[9], dep[9];
    for (int j = 0; j < 3; j++)
        for (int m = 0; m < 3; m++) {
            flat[j * 3 + m] = ks[j];
            dep[j * 3 + m] = ks[j] * (1.0 + c * is[m] / 3.0);
        }
    vc_profile *prof = cycle_profile();
    for (int pwm = 0; pwm < 2; pwm++) {
        vc_tran_result *r[2] = {NULL, NULL};
        for (int table = 0; table < 2; table++) {
            vc_tran_params p;
            vc_fw_params fw;
            perfect(&p, &fw);
            p.pwm = pwm ? VC_TRAN_SWITCHED : VC_TRAN_AVERAGED;
            p.kfx_n = 3;
            p.kfx_y_m = ys;
            p.kfx_N_per_A = ks;
            if (table)
                p.lxi = (vc_tran_lxi){3, 3, ys, is, NULL, flat};
            assert_int_equal(vc_tran_run(&p, &fw, prof, &r[table], &err), VC_OK);
        }
        int same = r[0]->E_in_J == r[1]->E_in_J && r[0]->E_mech_J == r[1]->E_mech_J;
        for (int k = 0; k < r[0]->n; k++)
            same = same && r[0]->i_A[k] == r[1]->i_A[k] && r[0]->F_del_N[k] == r[1]->F_del_N[k];
        print_message("flat Kf(x, i) table against the Kf(x) table (%s): %s\n",
                      pwm ? "switched" : "averaged", same ? "bit for bit" : "DIFFERENT");
        assert_true(same);
        vc_tran_result_free(&r[0]);
        vc_tran_result_free(&r[1]);
    }
    double mech[2];
    for (int table = 0; table < 2; table++) {
        vc_tran_params p;
        vc_fw_params fw;
        perfect(&p, &fw);
        p.kfx_n = 3;
        p.kfx_y_m = ys;
        p.kfx_N_per_A = ks;
        if (table)
            p.lxi = (vc_tran_lxi){3, 3, ys, is, NULL, dep};
        vc_tran_result *r = NULL;
        assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
        double scale = r->E_in_J + r->E_joule_J + fabs(r->E_mech_J);
        double res = r->E_in_J - r->E_joule_J - r->E_mech_J - r->dE_mag_J;
        print_message("Kf(x%s) on the cycle: E_in %.9g J, Joule %.9g, mech %.9g, mag %.3g, "
                      "residual %.2g J\n", table ? ", i" : "", r->E_in_J, r->E_joule_J,
                      r->E_mech_J, r->dE_mag_J, res);
        assert_true(fabs(res) < 1e-12 * scale);
        mech[table] = r->E_mech_J;
        vc_tran_result_free(&r);
    }
    assert_true(fabs(mech[1] - mech[0]) > 1e-3 * fabs(mech[0]));
    vc_profile_free(&prof);
    /* held at 3 mm: Kf(3 mm, i) = 31.5 (1 + c i / 3) exactly (linear in y and in i) */
    prof = linear_profile(0.05, 1e-4, 3e-3, 0.0, F_const);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    p.lxi = (vc_tran_lxi){3, 3, ys, is, NULL, dep};
    vc_tran_result *r = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_OK);
    double i = r->i_A[r->n - 1], want = 31.5 * (1.0 + c * i / 3.0) * i;
    print_message("Kf(x, i) held at 3 mm: i %.6f A, F %.9g N, 31.5 (1 + c i / 3) i %.9g N\n", i,
                  r->F_del_N[r->n - 1], want);
    assert_true(fabs(r->F_del_N[r->n - 1] - want) < 1e-12 * want);
    assert_true(fabs(vc_tran_plant_kf_i(&p, -3e-3, 1.5) - 31.5 * (1 + c * 0.5)) < 1e-12);
    vc_tran_result_free(&r);
    dep[4] = -1.0;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &r, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "Kf(x, i) table entry 5"));
    vc_profile_free(&prof);
}

static double F_ramp(double t)
{
    return 5.0 + 350.0 * t; /* 5 N to 40 N over 0.1 s */
}

/* The field energy of the table's flux-linkage path at fixed x, W(i) = int_0^i s L(s) ds
 * for L piecewise linear in i between (ic[m], Lc[m]) (n points, held beyond: used only
 * inside), by the trapezoid-exact formula on each piece (s L(s) is quadratic there:
 * Simpson's rule is exact). */
static double w_path(const double *ic, const double *Lc, int n, double i)
{
    double W = 0, a = 0;
    double sgn = i < 0 ? -1 : 1;
    for (int step = 0; step < 4 * n; step++) {
        /* from a towards i, stopping at the table's points */
        double b = i;
        for (int m = 0; m < n; m++)
            if (sgn * (ic[m] - a) > 0 && sgn * (i - ic[m]) > 0) {
                b = ic[m];
                break;
            }
        double La, Lb, Lm, mid = 0.5 * (a + b);
        double pts[3] = {a, mid, b}, Ls[3];
        for (int q = 0; q < 3; q++) {
            double v = pts[q];
            int m = 0;
            while (m < n - 2 && v > ic[m + 1])
                m++;
            Ls[q] = Lc[m] + (Lc[m + 1] - Lc[m]) * (v - ic[m]) / (ic[m + 1] - ic[m]);
        }
        La = Ls[0];
        Lm = Ls[1];
        Lb = Ls[2];
        W += (b - a) / 6.0 * (a * La + 4 * mid * Lm + b * Lb);
        a = b;
        if (a == i)
            break;
    }
    return W;
}

/* The plant's L(x, i) table (transient.h). (1) A flat table (every entry the constant
 * L) gives the constant-L run bit for bit, moving through the table. (2) A table with
 * the incremental L of a saturated design: round_msl with the 4 mm 1010 back plate at
 * x = 0 (docs/fem.md, "Incremental inductance": 4.3144 mH at 0 A, 4.6840 mH at 3 A, so
 * L_inc(3 A) / L_inc(0) = 1.0857), scaled to this plant's 10 mH, with the coil held and
 * the force ramped from 5 to 40 N: the field energy the run books equals the table's
 * path integral int i L_inc(i) di between its first and last current within 1e-4 of it,
 * and differs from the constant-L (1/2) L i^2 by the table's amount (here +2.2 %,
 * asserted above 1 %); the energy balance closes. (3) Bad tables are refused. */
static void test_l_table(void **state)
{
    (void)state;
    vc_error err;
    static const double ys[3] = {-6e-3, 0.0, 6e-3}, is[3] = {-3.0, 0.0, 3.0};
    double flat[9];
    for (int k = 0; k < 9; k++)
        flat[k] = 10e-3;
    vc_profile *prof = cycle_profile();
    vc_tran_result *r[2] = {NULL, NULL};
    for (int table = 0; table < 2; table++) {
        vc_tran_params p;
        vc_fw_params fw;
        perfect(&p, &fw);
        if (table) {
            p.lxi = (vc_tran_lxi){3, 3, ys, is, flat, NULL};
        }
        assert_int_equal(vc_tran_run(&p, &fw, prof, &r[table], &err), VC_OK);
    }
    double dmax = 0;
    for (int k = 0; k < r[0]->n; k++)
        dmax = fmax(dmax, fabs(r[1]->i_A[k] - r[0]->i_A[k]));
    print_message("flat L(x, i) table against constant L: largest current difference %.3g A\n",
                  dmax);
    assert_true(dmax == 0.0);
    assert_true(r[1]->dE_mag_J == r[0]->dE_mag_J);
    vc_tran_result_free(&r[0]);
    vc_tran_result_free(&r[1]);
    vc_profile_free(&prof);

    const double sat = 4.6840 / 4.3144, Lsat[3] = {10e-3 * sat, 10e-3, 10e-3 * sat};
    double tab[6];
    for (int j = 0; j < 2; j++)
        for (int m = 0; m < 3; m++)
            tab[j * 3 + m] = Lsat[m];
    static const double ys2[2] = {-6e-3, 6e-3};
    prof = linear_profile(0.1, 1e-4, 1e-3, 0.0, F_ramp);
    vc_tran_params p;
    vc_fw_params fw;
    perfect(&p, &fw);
    p.lxi = (vc_tran_lxi){2, 3, ys2, is, tab, NULL};
    vc_tran_result *t = NULL;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &t, &err), VC_OK);
    double i0 = t->i_A[0], i1 = t->i_A[t->n - 1];
    double W = w_path(is, Lsat, 3, i1) - w_path(is, Lsat, 3, i0);
    double Wc = 0.5 * 10e-3 * (i1 * i1 - i0 * i0);
    double scale = t->E_in_J + t->E_joule_J + fabs(t->E_mech_J);
    double res = t->E_in_J - t->E_joule_J - t->E_mech_J - t->dE_mag_J;
    print_message("saturated L(i): %.4f -> %.4f A, dE_mag %.6g J, int i L di %.6g J (%+.2g), "
                  "constant L %.6g J (table %+.2f %%)\n",
                  i0, i1, t->dE_mag_J, W, t->dE_mag_J / W - 1, Wc, 100 * (W / Wc - 1));
    assert_true(i1 > 1.0 && i0 < 0.2);
    assert_true(fabs(t->dE_mag_J / W - 1) < 1e-4);
    assert_true(W / Wc - 1 > 0.01);
    assert_true(fabs(res) < 1e-12 * scale);
    assert_true(fabs(vc_tran_plant_l(&p, 0.0, 3.0) - Lsat[2]) < 1e-15);
    assert_true(fabs(vc_tran_plant_l(&p, 0.0, 1.5) - 0.5 * (Lsat[1] + Lsat[2])) < 1e-15);
    vc_tran_result_free(&t);

    static const double bad_i[3] = {0.0, -3.0, 3.0};
    p.lxi.i_A = bad_i;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &t, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "L(x, i) table current 2"));
    p.lxi.i_A = is;
    tab[4] = 0.0;
    assert_int_equal(vc_tran_run(&p, &fw, prof, &t, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "L(x, i) table entry 5"));
    vc_profile_free(&prof);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rl_step_closed_form),
        cmocka_unit_test(test_energy_balance),
        cmocka_unit_test(test_perfect_tracking),
        cmocka_unit_test(test_mismatch_steady_state),
        cmocka_unit_test(test_thermal),
        cmocka_unit_test(test_checks),
        cmocka_unit_test(test_switched_vs_averaged),
        cmocka_unit_test(test_kf_table),
        cmocka_unit_test(test_l_table),
        cmocka_unit_test(test_kf_xi_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
