/* test_haptic.c - the real-time action model against the adaptive one, and the haptic
 * loop: perfect plant renders the target one update late to round-off, energy balances,
 * passivity of the shipped loop and a too-stiff wall detected as active, the dip's
 * phases against the acoustic action, the command line. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <cjson/cJSON.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "haptic/haptic.h"
#include "control/control.h"
#include "core/design.h"
#include "profiles/action.h"
#include "haptic_testutil.h"
#include "testutil.h"

/* The stepper fed the exact key motion at update period T against the adaptive BDF
 * model's front force on the same grid. */
typedef struct {
    double rms, F_rms, max;
    double t_letoff_ad, t_letoff_fw, t_strike_ad, t_strike_fw, v_strike_ad, v_strike_fw;
    int n_letoff_ad, n_letoff_fw, n_strike_ad, n_strike_fw;
    double F0_ad, F0_fw;
} cmp;

static void compare_ap(const vc_action_params *app, vc_profile_kind kind, double h_max,
                       int implicit, double T, cmp *c)
{
    vc_action_params ap = *app;
    vc_error err;
    vc_error_clear(&err);
    vc_fw_action_params fp;
    assert_int_equal(vc_ctl_action_params(&ap, h_max, &fp, &err), VC_OK);
    fp.implicit = implicit;
    vc_gen_opts go;
    vc_gen_opts_default(&go);
    vc_keymotion km;
    assert_int_equal(vc_profile_kind_motion(kind, &ap, &go, &km, &err), VC_OK);
    vc_action_sim_opts so;
    vc_action_sim_opts_default(&so);
    so.dt_s = T;
    vc_action_result *r = NULL;
    assert_int_equal(vc_action_simulate(&ap, &km, &so, &r, &err), VC_OK);
    vc_fw_action *s = malloc(sizeof *s);
    assert_non_null(s);
    assert_int_equal(vc_fw_action_init(s, &fp), 0);
    double se = 0, sr = 0, mx = 0;
    for (int i = 0; i < r->profile->n; i++) {
        double t = i * T, X, V, A;
        vc_keymotion_eval(&km, t, &X, &V, &A);
        double F = vc_fw_action_advance(s, t, X, V, A);
        if (i == 0)
            c->F0_fw = F;
        double d = F - r->F_front_action_N[i];
        se += d * d;
        sr += r->F_front_action_N[i] * r->F_front_action_N[i];
        mx = fabs(d) > mx ? fabs(d) : mx;
    }
    c->F0_ad = r->F_front_action_N[0];
    c->rms = sqrt(se / r->profile->n);
    c->F_rms = sqrt(sr / r->profile->n);
    c->max = mx;
    c->n_letoff_ad = r->ev.n_letoff;
    c->n_letoff_fw = s->ev.n_letoff;
    c->n_strike_ad = r->ev.n_strike;
    c->n_strike_fw = s->ev.n_strike;
    c->t_letoff_ad = r->ev.n_letoff ? r->ev.t_letoff[0] : -1;
    c->t_letoff_fw = s->ev.n_letoff ? s->ev.t_letoff[0] : -1;
    c->t_strike_ad = r->ev.n_strike ? r->ev.t_strike[0] : -1;
    c->t_strike_fw = s->ev.n_strike ? s->ev.t_strike[0] : -1;
    c->v_strike_ad = r->ev.n_strike ? r->ev.v_strike[0] : 0;
    c->v_strike_fw = s->ev.n_strike ? s->ev.v_strike[0] : 0;
    free(s);
    vc_action_result_free(&r);
}

/* The grand (data/actions/grand.ini's values). */
static void compare(vc_profile_kind kind, double h_max, int implicit, double T, cmp *c)
{
    vc_action_params ap;
    vc_action_params_default(&ap);
    compare_ap(&ap, kind, h_max, implicit, T, c);
}

/* The accuracy bounds on the struck touches (docs/haptic.md): F RMS difference
 * <= 0.10 N, the hammer's speed at string contact within 1 %, let-off and string
 * contact within 0.2 ms, the same counts of both. Returns 1 when all hold. */
static int within_bounds(const cmp *c)
{
    if (c->n_letoff_fw != c->n_letoff_ad || c->n_strike_fw != c->n_strike_ad || c->n_letoff_ad < 1)
        return 0;
    if (!(c->rms <= 0.10) || !(fabs(c->t_letoff_fw - c->t_letoff_ad) <= 2e-4))
        return 0;
    if (c->n_strike_ad > 0 && !(fabs(c->t_strike_fw - c->t_strike_ad) <= 2e-4 &&
                                fabs(c->v_strike_fw / c->v_strike_ad - 1.0) <= 0.01))
        return 0;
    return 1;
}

static void print_cmp(const char *what, const cmp *c)
{
    print_message("%s: F RMS diff %.4g N of %.4g N (max %.3g); let-off %.5f/%.5f s; strike "
                  "%.5f/%.5f s at %.4f/%.4f m/s\n",
                  what, c->rms, c->F_rms, c->max, c->t_letoff_ad, c->t_letoff_fw, c->t_strike_ad,
                  c->t_strike_fw, c->v_strike_ad, c->v_strike_fw);
}

/* The shipped stepper (linearly implicit, 20 steps of 50.05 us per 1 kHz update, fed the
 * exact key motion at the updates): the static dip to 1e-3 N RMS, the struck touches
 * within the bounds. The static weight at rest (no step yet) is the adaptive
 * model's rest to 1e-9. */
static void test_stepper_vs_adaptive(void **state)
{
    (void)state;
    const vc_profile_kind kinds[3] = {VC_PROFILE_STATIC_DIP, VC_PROFILE_SOFT, VC_PROFILE_DOUBLE_BLOW};
    for (int k = 0; k < 3; k++) {
        cmp c;
        compare(kinds[k], 0.0, 1, 1e-3, &c);
        print_cmp(vc_profile_kind_str(kinds[k]), &c);
        assert_true(fabs(c.F0_fw - c.F0_ad) < 1e-9 * fabs(c.F0_ad));
        if (kinds[k] == VC_PROFILE_STATIC_DIP) {
            assert_true(c.rms < 1e-3);
            assert_true(c.n_letoff_ad >= 1 && c.n_letoff_fw == c.n_letoff_ad);
            assert_true(fabs(c.t_letoff_fw - c.t_letoff_ad) < 2e-4);
        } else {
            assert_true(within_bounds(&c));
        }
    }
}

/* The bounds can fail: the same touches with the stepper made worse - the step twice
 * as long (100 us: the soft touch), or the implicit term removed (semi-implicit Euler at
 * 50 us, nearly nine times its stability bound: the double blow) - break them; the
 * semi-implicit Euler of before, at its bound (5.73 us, 175 steps per update), meets
 * them. */
static void test_stepper_made_worse(void **state)
{
    (void)state;
    vc_action_params ap;
    vc_action_params_default(&ap);
    double hb = vc_ctl_action_substep(&ap, VC_CTL_ACTION_F_MAX_N);
    print_message("semi-implicit bound %.4g us, implicit step %.4g us\n", 1e6 * hb,
                  1e6 * VC_CTL_ACTION_STEP_S);
    assert_true(hb > 1e-6 && hb < 2e-5 && VC_CTL_ACTION_STEP_S > 4.0 * hb);
    cmp twice, explicit_big, explicit_ok;
    compare(VC_PROFILE_SOFT, 2.0 * VC_CTL_ACTION_STEP_S, 1, 1e-3, &twice);
    compare(VC_PROFILE_DOUBLE_BLOW, VC_CTL_ACTION_STEP_S, 0, 1e-3, &explicit_big);
    compare(VC_PROFILE_DOUBLE_BLOW, hb, 0, 1e-3, &explicit_ok);
    print_cmp("soft, step x2", &twice);
    print_cmp("double blow, no implicit term", &explicit_big);
    print_cmp("double blow, semi-implicit at its bound", &explicit_ok);
    assert_false(within_bounds(&twice));
    assert_false(within_bounds(&explicit_big));
    assert_true(explicit_big.rms > 10.0 * explicit_ok.rms);
    assert_true(within_bounds(&explicit_ok));
}

/* Stein's Prellzungenmechanik in the same stepper against its own adaptive model
 * (profiles/action_pzm.c): the same bounds on the struck touches (its let-off is the
 * beak passing the lip's corner, as the adaptive model records it), the static dip to
 * 1e-3 N, the rest to 1e-9, at its default step (83 us, 12 per update); twice that step
 * breaks the bounds on both touches. */
static void test_stepper_vs_adaptive_stein(void **state)
{
    (void)state;
    vc_action_params ap;
    vc_action_params_default_pzm(&ap);
    print_message("Stein: semi-implicit bound %.4g us\n",
                  1e6 * vc_ctl_action_substep(&ap, VC_CTL_ACTION_F_MAX_N));
    const vc_profile_kind kinds[3] = {VC_PROFILE_STATIC_DIP, VC_PROFILE_SOFT,
                                      VC_PROFILE_DOUBLE_BLOW};
    for (int k = 0; k < 3; k++) {
        cmp c;
        compare_ap(&ap, kinds[k], 0.0, 1, 1e-3, &c);
        print_cmp(vc_profile_kind_str(kinds[k]), &c);
        assert_true(fabs(c.F0_fw - c.F0_ad) < 1e-9 * fabs(c.F0_ad));
        if (kinds[k] == VC_PROFILE_STATIC_DIP) {
            assert_true(c.rms < 1e-3);
            assert_int_equal(c.n_letoff_fw, c.n_letoff_ad);
        } else {
            assert_true(within_bounds(&c));
        }
    }
    assert_true(VC_CTL_ACTION_STEP_PZM_S > 1.5 * VC_CTL_ACTION_STEP_S);
    for (int k = 1; k < 3; k++) {
        cmp big;
        compare_ap(&ap, kinds[k], 2.0 * VC_CTL_ACTION_STEP_PZM_S, 1, 1e-3, &big);
        print_cmp("step x2", &big);
        assert_false(within_bounds(&big));
    }
}

/* Felt exponents the firmware cannot raise to (no pow) are refused, the grand's and
 * the PZM's. */
static void test_rejects_exponent(void **state)
{
    (void)state;
    vc_action_params ap;
    vc_action_params_default(&ap);
    ap.cap_p = 2.2;
    vc_fw_action_params fp;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_ctl_action_params(&ap, 0.0, &fp, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "wippen.cushion_p"));
    /* Stein's action: its loop felt too */
    vc_action_params_default_pzm(&ap);
    ap.pzm.loop_p = 1.7;
    vc_error_clear(&err);
    assert_int_equal(vc_ctl_action_params(&ap, 0.0, &fp, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "loop.p"));
    vc_action_params_default_pzm(&ap);
    assert_int_equal(vc_ctl_action_params(&ap, 0.0, &fp, &err), VC_OK);
    assert_int_equal(fp.kind, VC_FW_ACTION_PZM);
}

static vc_design_file *load(void)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    return df;
}

/* The shipped design with the FEM's Kf (35.19 N/A, as `vcoil run --as-is` verifies it)
 * for plant and controller; NULL under valgrind (VC_TEST_LIGHT), where the two or three
 * full runs of the tests below are left to make asan. */
static vc_design_file *load_fem_kf(void)
{
    if (getenv("VC_TEST_LIGHT")) {
        print_message("skipped under valgrind (VC_TEST_LIGHT)\n");
        return NULL;
    }
    vc_design_file *df = load();
    df->d.plant.kf_N_per_A = df->d.control.kf_N_per_A = 35.19;
    return df;
}

/* Delay compensation: a light finger press (1 N, the marginal case for passivity) on
 * the design with its FEM Kf. Run causally (--lead 0) the loop renders the felts 1.1 ms
 * late, which puts energy into the key (K tau v^2) and slows the hammer; running the
 * action model ahead by the mean delay (the default, delay + T/2 = 0.6 ms) must take
 * more energy out of the key than the causal loop and bring the hammer's let-off speed
 * closer to the acoustic action's. */
static void test_lead_compensates_delay(void **state)
{
    (void)state;
    vc_design_file *df = load_fem_kf();
    if (!df)
        return;
    vc_error err;
    vc_error_clear(&err);
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.drive = VC_HAPTIC_FINGER;
    o.force_N = 1.0;
    vc_haptic_result r[2];
    for (int k = 0; k < 2; k++) {
        o.lead_s = k == 0 ? 0.0 : -1.0;
        assert_int_equal(vc_haptic_run(&df->d, &o, &r[k], &err), VC_OK);
        print_message("lead %.3g ms: W_dev %.4g mJ (acoustic %.4g), hammer at let-off %+.2f %%\n",
                      1e3 * r[k].lead_s, 1e3 * r[k].W_dev_J, 1e3 * r[k].W_ref_J,
                      100 * (r[k].v_letoff / r[k].v_letoff_ref - 1));
    }
    assert_true(r[0].lead_s == 0.0);
    assert_true(fabs(r[1].lead_s - 0.6e-3) < 1e-12); /* 100 us + 1 ms / 2 */
    assert_true(r[1].W_dev_J < r[0].W_dev_J);
    assert_true(r[1].W_dev_J < 0); /* passive */
    assert_true(fabs(r[1].v_letoff / r[1].v_letoff_ref - 1) <
                fabs(r[0].v_letoff / r[0].v_letoff_ref - 1));
    for (int k = 0; k < 2; k++)
        vc_haptic_free(&r[k]);
    vc_design_free(&df);
}

/* The design's plant.kfx in the haptic plant (docs/fit.md): a uniform table at the
 * design's own Kf changes nothing, bit for bit; a uniform 0.9 Kf table, which the
 * controller compensates with the same table, asks 1/0.9 the current for the same
 * force, so the Joule energy grows by 1/0.81 while the key feels the same (sensor
 * noise off, so the two runs differ only by Kf). */
static void test_plant_kfx(void **state)
{
    (void)state;
    vc_design_file *df = load_fem_kf();
    if (!df)
        return;
    vc_error err;
    vc_error_clear(&err);
    df->d.sensors.noise_m = 0;
    char dir[] = "/tmp/vc_hkfx_XXXXXX";
    assert_non_null(mkdtemp(dir));
    static const double scale[3] = {0, 1.0, 0.9};
    vc_haptic_result r[3];
    for (int k = 0; k < 3; k++) {
        df->d.plant.kfx[0] = df->d.files.kfx[0] = '\0';
        if (scale[k] > 0) {
            snprintf(df->d.files.kfx, sizeof df->d.files.kfx, "%s/k%d.csv", dir, k);
            snprintf(df->d.plant.kfx, sizeof df->d.plant.kfx, "k%d.csv", k);
            FILE *fp = fopen(df->d.files.kfx, "w");
            assert_non_null(fp);
            fprintf(fp, "x_m,Kf_N_per_A\n-0.008,%.17g\n0.008,%.17g\n", 35.19 * scale[k],
                    35.19 * scale[k]);
            fclose(fp);
        }
        vc_haptic_opts o;
        vc_haptic_opts_default(&o);
        assert_int_equal(vc_haptic_run(&df->d, &o, &r[k], &err), VC_OK);
        assert_int_equal(r[k].kfx_n, scale[k] > 0 ? 2 : 0);
        unlink(df->d.files.kfx);
    }
    rmdir(dir);
    print_message("plant.kfx: Joule %.6g / %.6g / %.6g mJ, W %.6g / %.6g / %.6g mJ\n",
                  1e3 * r[0].E_joule_J, 1e3 * r[1].E_joule_J, 1e3 * r[2].E_joule_J,
                  1e3 * r[0].W_dev_J, 1e3 * r[1].W_dev_J, 1e3 * r[2].W_dev_J);
    assert_true(r[1].E_joule_J == r[0].E_joule_J && r[1].W_dev_J == r[0].W_dev_J);
    assert_true(fabs(r[2].E_joule_J / r[0].E_joule_J * 0.81 - 1) < 1e-3);
    assert_true(fabs(r[2].W_dev_J / r[0].W_dev_J - 1) < 1e-2);
    for (int k = 0; k < 3; k++)
        vc_haptic_free(&r[k]);
    vc_design_free(&df);
}

/* Perfect plant, ideal sensors, no delay, the sampling a multiple of the update: the
 * current the ZOH law asks for at update k is the one the coil carries at update k+1,
 * so the rendered F_act equals the calculated one a period later to round-off while the
 * key cruises (the law is exact for a constant speed). The coil's energy balance
 * closes to round-off. */
static void test_perfect_plant(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_error err;
    vc_error_clear(&err);
    df->d.sensors.sample_rate_Hz = 20e3;
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.ideal = 1;
    o.delay_s = 0.0;
    o.speed_m_per_s = 0.05;
    vc_haptic_result r;
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_OK);
    double worst = 0, scale = 0;
    int n = 0;
    for (int k = 1; k < r.n; k++) {
        double X = r.X_m[k];
        /* cruise: the speed constant and the ramp's transient decayed (by exp(-T R/L)
         * each update: 1e-14 N from 2 mm on) */
        if (X < 2e-3 || X > 4e-3)
            continue;
        double e = fabs(r.F_act_N[k] - r.F_act_calc_N[k - 1]);
        worst = e > worst ? e : worst;
        scale = fabs(r.F_act_N[k]) > scale ? fabs(r.F_act_N[k]) : scale;
        n++;
    }
    print_message("perfect plant: %d cruise samples, |F_act(t_k+1) - F_act_calc(t_k)| <= %.3g N "
                  "(of %.3g N); stated delay %.3g ms\n",
                  n, worst, scale, 1e3 * r.latency_s);
    assert_true(n > 50);
    assert_true(worst < 1e-12 * scale);
    assert_true(fabs(r.latency_s - 1e-3) < 1e-12);
    /* and not trivially: one update late is not zero updates late */
    double lag0 = 0;
    for (int k = 1; k < r.n; k++)
        if (r.X_m[k] > 2e-3 && r.X_m[k] < 4e-3)
            lag0 = fmax(lag0, fabs(r.F_act_N[k] - r.F_act_calc_N[k]));
    assert_true(lag0 > 1e3 * worst);
    double res = r.E_in_J - r.E_joule_J - r.E_mech_J - r.dE_mag_J;
    assert_true(fabs(res) < 1e-12 * r.E_joule_J);
    vc_haptic_free(&r);
    vc_design_free(&df);
}

/* The shipped loop on the dip at 0.01 m/s (the criteria): phases B-D within
 * 0.3 mm of the acoustic action, let-off within 1 ms; the device's work on the key
 * (exact, from the RL steps) agrees with the work of the recorded rendered force (a
 * second, sampled method) and is negative (passive) like the action's own; the press
 * too. */
static void test_dip(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_error err;
    vc_error_clear(&err);
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    vc_haptic_result r;
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_OK);
    print_message("dip: RMS %.4g N of down-weight %.4g N; phases %.3f/%.3f %.3f/%.3f %.3f/%.3f mm; "
                  "W %.4g / %.4g mJ\n",
                  r.rms_diff_N, r.down_weight_N, 1e3 * r.ph_ref_m[0], 1e3 * r.ph_dev_m[0],
                  1e3 * r.ph_ref_m[1], 1e3 * r.ph_dev_m[1], 1e3 * r.ph_ref_m[2], 1e3 * r.ph_dev_m[2],
                  1e3 * r.W_dev_J, 1e3 * r.W_ref_J);
    for (int p = 0; p < VC_HAPTIC_NPH; p++) {
        assert_true(r.ph_ref_m[p] > 0 && r.ph_dev_m[p] > 0);
        assert_true(fabs(r.ph_dev_m[p] - r.ph_ref_m[p]) < 3e-4);
    }
    /* the damper between 3 and 4.5 mm, the key bed at 9.5 mm (Fig. 23) */
    assert_true(r.ph_ref_m[VC_HAPTIC_PH_B] > 3e-3 && r.ph_ref_m[VC_HAPTIC_PH_B] < 4.5e-3);
    assert_true(fabs(r.ph_ref_m[VC_HAPTIC_PH_D] - 9.5e-3) < 1e-9);
    /* 50 g down-weight (the action file's calibration) */
    assert_true(fabs(r.down_weight_N / VC_GRAVITY_M_PER_S2 - 0.050) < 0.005);
    assert_true(fabs(r.t_letoff_s - r.t_letoff_ref_s) < 1e-3);
    assert_true(r.W_dev_J < 0 && r.W_ref_J < 0);
    vc_haptic_free(&r);

    o.drive = VC_HAPTIC_PRESS;
    o.velocity_m_per_s = 0.3;
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_OK);
    /* the device's work from the recorded rendered force (Kf i) and the coil's speed
     * (the key motion is smooth between the 0.1 ms samples) */
    vc_action_params *ap = &r.ap;
    double k = ap->key_actuator_arm_m / ap->key_front_arm_m, W = 0;
    for (int i = 1; i < r.n; i++)
        W -= 0.5 * (r.F_act_N[i] + r.F_act_N[i - 1]) * k * (r.X_m[i] - r.X_m[i - 1]);
    print_message("press: W exact %.5g mJ, sampled %.5g mJ; strike %.4f/%.4f s\n", 1e3 * r.E_mech_J,
                  1e3 * W, r.t_strike_s, r.t_strike_ref_s);
    assert_true(fabs(W - r.E_mech_J) < 0.02 * fabs(r.E_mech_J));
    assert_true(r.W_dev_J < 0);
    assert_true(fabs(r.t_strike_s - r.t_strike_ref_s) < 1e-3);
    vc_haptic_free(&r);
    vc_design_free(&df);
}

/* A lossless virtual wall through the loop's delay: a soft one is paid for by the key's
 * bushings, a too-stiff one puts net energy into the key (active), and the bisection's
 * Z-width sits between them and near the delay estimate. */
static void test_too_stiff_is_active(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.speed_m_per_s = 0.1;
    o.hold_s = 0.05;
    o.wall_at_m = 0.005;
    /* the loop without the passivity controller, then with it (the default) */
    double K[3] = {200.0, 3000.0, 3000.0}, po[3] = {0.0, 0.0, -1.0};
    double net[3];
    for (int i = 0; i < 3; i++) {
        o.wall_k_N_per_m = K[i];
        o.po_damping_N_s_per_m = po[i];
        vc_test_haptic_work w = vc_test_haptic_run_work(&df->d, &o);
        assert_int_equal(w.n_saturated, 0);
        net[i] = w.W_dev_J + w.W_key_J;
        print_message("wall %g N/m, passivity controller %s: device %.4g mJ, bushings %.4g mJ\n",
                      K[i], po[i] == 0 ? "off" : "on", 1e3 * w.W_dev_J, 1e3 * w.W_key_J);
    }
    assert_true(net[0] <= 0);
    assert_true(net[1] > 0);
    assert_true(net[2] <= 0); /* the controller takes back what the delay generated */
    vc_design_free(&df);
}

/* Stein's light key under the finger (docs/haptic.md, section 3): the passivity
 * controller makes the 1, 2 and 5 N presses passive at the shipped 1 kHz loop; without it
 * the 1 N press puts energy into the key, and so it does with a cap three times the
 * delayed damper's stability limit, the key's and the coil's mass over an update (six
 * times the default: a controller that is unstable itself). */
static void test_passivity_controller_stein(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.drive = VC_HAPTIC_FINGER;
    o.action = "data/actions/stein.ini";
    const double F[3] = {1.0, 2.0, 5.0};
    double cap = 0;
    for (int k = 0; k < 3; k++) {
        o.force_N = F[k];
        vc_test_haptic_work w = vc_test_haptic_run_work(&df->d, &o);
        cap = w.po_cap_N_s_per_m;
        print_message("Stein finger %g N: W_dev %.4g mJ (acoustic %.4g), cap %.4g N s/m\n", F[k],
                      1e3 * w.W_dev_J, 1e3 * w.W_ref_J, cap);
        assert_true(w.W_dev_J < 0);
    }
    o.force_N = 1.0;
    const double bad[2] = {0.0, 6.0 * cap};
    for (int k = 0; k < 2; k++) {
        o.po_damping_N_s_per_m = bad[k];
        vc_test_haptic_work w = vc_test_haptic_run_work(&df->d, &o);
        print_message("Stein finger 1 N, cap %.4g N s/m: W_dev %+.4g mJ\n", bad[k], 1e3 * w.W_dev_J);
        assert_true(w.W_dev_J > 0);
    }
    vc_design_free(&df);
}

/* The model key on its coupling (docs/haptic.md, "The key inside the step"): under the
 * 10 N finger the prescribed key lets the rendered capstan rattle and the hammer leaves
 * more than 5 % slow; the coupled model key (vc_ctl_action_key's share of the key's
 * mass) brings it within 3 % of the acoustic action, passive, and the slow dip's let-off
 * stays within 1 ms (the coupling's feed-forward). */
static void test_model_key(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_error err;
    vc_error_clear(&err);
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.drive = VC_HAPTIC_FINGER;
    o.force_N = 10.0;
    const double m[2] = {0.0, -1.0};
    double rel[2];
    for (int k = 0; k < 2; k++) {
        o.model_key_mass_kg = m[k];
        vc_haptic_result r;
        assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_OK);
        assert_true(r.v_letoff > 0 && r.v_letoff_ref > 0);
        rel[k] = r.v_letoff / r.v_letoff_ref - 1.0;
        print_message("finger 10 N, model key %g kg: hammer at let-off %+.2f %%, W_dev %.4g mJ\n",
                      m[k], 100.0 * rel[k], 1e3 * r.W_dev_J);
        if (k == 1)
            assert_true(r.W_dev_J < 0);
        vc_haptic_free(&r);
    }
    assert_true(fabs(rel[0]) > 0.05);
    assert_true(fabs(rel[1]) < 0.03);
    vc_haptic_opts_default(&o);
    o.model_key_mass_kg = -1.0;
    vc_haptic_result r;
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_OK);
    assert_true(fabs(r.t_letoff_s - r.t_letoff_ref_s) < 1e-3);
    assert_true(r.W_dev_J < 0);
    vc_haptic_free(&r);
    o.model_key_mass_kg = 5e3; /* rejected, not clamped */
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "model key mass"));
    vc_design_free(&df);
}

/* The shipped settings (the passivity controller on) are passive at every dip and finger
 * press of the sweep; without the controller every dip over 0.01-0.6 m/s still is (the
 * acoustic action too) and the Z-width lies within a factor 1.5 of the delay estimate
 * F_f dip / (tau v dx); with the rendered felts softened ten times, every dip and every
 * finger press (1-20 N) is; that third sweep is left out under valgrind (VC_TEST_LIGHT). */
static void test_passivity(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_error err;
    vc_error_clear(&err);
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    vc_haptic_passivity p;
    /* the shipped loop (the passivity controller on): passive at every speed and press */
    assert_int_equal(vc_haptic_passivity_run(&df->d, &o, NULL, 0, NULL, &p, &err), VC_OK);
    print_message("shipped loop: Z-width %.4g N/m\n", p.zwidth_N_per_m);
    assert_true(p.passive);
    /* the loop itself (controller off) against the delay estimate */
    o.po_damping_N_s_per_m = 0;
    assert_int_equal(vc_haptic_passivity_run(&df->d, &o, NULL, 0, NULL, &p, &err), VC_OK);
    assert_int_equal(p.n, 6);
    assert_int_equal(p.n_finger, 5);
    for (int k = 0; k < p.n; k++) {
        print_message("%.3f m/s: device %.4g mJ, acoustic %.4g mJ\n", p.speed_m_per_s[k],
                      1e3 * p.W_dev_J[k], 1e3 * p.W_ref_J[k]);
        assert_true(p.W_dev_J[k] <= 0);
        assert_true(p.W_ref_J[k] < 0);
    }
    for (int k = 0; k < p.n_finger; k++)
        assert_true(p.W_fref_J[k] < 0);
    print_message("Z-width %.4g N/m, estimate %.4g N/m\n", p.zwidth_N_per_m, p.zwidth_estimate_N_per_m);
    assert_true(p.zwidth_N_per_m > p.zwidth_estimate_N_per_m / 1.5);
    assert_true(p.zwidth_N_per_m < p.zwidth_estimate_N_per_m * 1.5);
    if (getenv("VC_TEST_LIGHT")) {
        /* under valgrind (tests/run.sh): the second sweep runs the same code again */
        print_message("softened-felt sweep skipped under valgrind (make test runs it)\n");
        vc_design_free(&df);
        return;
    }
    o.felt_scale = 0.1;
    assert_int_equal(vc_haptic_passivity_run(&df->d, &o, NULL, 0, NULL, &p, &err), VC_OK);
    for (int k = 0; k < p.n_finger; k++)
        print_message("softened felts, finger %g N: device %.4g mJ, acoustic %.4g mJ\n",
                      p.finger_N[k], 1e3 * p.W_fdev_J[k], 1e3 * p.W_fref_J[k]);
    assert_true(p.passive);
    vc_design_free(&df);
}

/* The loop's record for the target's replay (make target, docs/firmware.md): the lead
 * first, one U line per update with the command the loop sent, one S line per sample;
 * a file that cannot be written is an error and leaves nothing behind. */
static void test_trace(void **state)
{
    (void)state;
    vc_design_file *df = load();
    vc_error err;
    vc_error_clear(&err);
    vc_haptic_opts o;
    vc_haptic_opts_default(&o);
    o.drive = VC_HAPTIC_FINGER;
    o.trace = "build/tests/test_haptic_finger.trace";
    vc_haptic_result r;
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_OK);
    FILE *fp = fopen(o.trace, "r");
    assert_non_null(fp);
    char line[256];
    long nu = 0, ns = 0, nl = 0, first_data = 0;
    double lead = -1, t_last = -1;
    while (fgets(line, sizeof line, fp)) {
        if (line[0] == 'L') {
            nl++;
            lead = strtod(line + 1, NULL);
            assert_true(nu == 0 && ns == 0);
        } else if (line[0] == 'U') {
            char *e;
            double t = strtod(line + 1, &e);
            assert_true(t > t_last);
            t_last = t;
            nu++;
        } else if (line[0] == 'S') {
            ns++;
            first_data = 1;
        }
    }
    fclose(fp);
    print_message("trace: lead %g s, %ld updates, %ld samples (loop: %ld updates)\n", lead, nu, ns,
                  r.updates);
    assert_int_equal(nl, 1);
    assert_true(first_data);
    assert_true(fabs(lead - r.lead_s) < 1e-15);
    assert_int_equal(nu, r.updates);
    /* 23 kHz samples at 1 kHz updates, plus the filled window at the start */
    assert_true(labs(ns - (nu - 1) * 23 - (r.fw.window + 1)) <= nu);
    vc_haptic_free(&r);
    o.trace = "build/tests/no_such_dir/x.trace";
    assert_int_equal(vc_haptic_run(&df->d, &o, &r, &err), VC_ERR_IO);
    assert_null(fopen("build/tests/no_such_dir/x.trace.tmp", "r"));
    vc_design_free(&df);
}

/* The command: JSON of the finger press, Stein's action by --action, a missing action
 * file, a bad drive word. */
static void test_cli(void **state)
{
    (void)state;
    char *out = NULL, *er = NULL;
    int rc = vc_test_vcoil_run("haptic data/designs/grand_key.ini --drive finger --json", &out, &er);
    assert_int_equal(rc, 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double v = vc_test_json_num(j, "v_letoff_m_per_s"), vr = vc_test_json_num(j, "v_letoff_ref_m_per_s");
    print_message("finger: hammer at let-off %.4g m/s, acoustic %.4g m/s\n", v, vr);
    assert_true(v > 0.5 && vr > 0.5);
    assert_true(fabs(v / vr - 1.0) < 0.15);
    assert_true(vc_test_json_num(j, "t_key_bed_s") > 0);
    cJSON_Delete(j);
    free(out);
    free(er);
    /* --action: Stein's PZM rendered in the loop, against its own adaptive model */
    rc = vc_test_vcoil_run("haptic data/designs/grand_key.ini --action data/actions/stein.ini "
                           "--drive press --json",
                           &out, &er);
    assert_int_equal(rc, 0);
    j = cJSON_Parse(out);
    assert_non_null(j);
    double ts = vc_test_json_num(j, "t_strike_s"), tsr = vc_test_json_num(j, "t_strike_ref_s");
    v = vc_test_json_num(j, "v_strike_m_per_s");
    vr = vc_test_json_num(j, "v_strike_ref_m_per_s");
    print_message("Stein press: string contact %.4f s at %.4g m/s, acoustic %.4f s at %.4g m/s\n",
                  ts, v, tsr, vr);
    assert_true(ts > 0 && tsr > 0 && fabs(ts - tsr) < 5e-4);
    assert_true(vr > 1.0 && fabs(v / vr - 1.0) < 0.05);
    cJSON_Delete(j);
    free(out);
    free(er);
    rc = vc_test_vcoil_run("haptic data/designs/grand_key.ini --action out/no_such_action.ini", &out,
                           &er);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(er, "no_such_action.ini"));
    free(out);
    free(er);
    rc = vc_test_vcoil_run("haptic data/designs/grand_key.ini --drive slap", &out, &er);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(er, "not dip, press or finger"));
    free(out);
    free(er);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stepper_vs_adaptive),
        cmocka_unit_test(test_stepper_made_worse),
        cmocka_unit_test(test_stepper_vs_adaptive_stein),
        cmocka_unit_test(test_rejects_exponent),
        cmocka_unit_test(test_perfect_plant),
        cmocka_unit_test(test_lead_compensates_delay),
        cmocka_unit_test(test_plant_kfx),
        cmocka_unit_test(test_dip),
        cmocka_unit_test(test_too_stiff_is_active),
        cmocka_unit_test(test_passivity_controller_stein),
        cmocka_unit_test(test_model_key),
        cmocka_unit_test(test_passivity),
        cmocka_unit_test(test_trace),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
