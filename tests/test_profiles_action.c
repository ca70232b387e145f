/* test_profiles_action.c - the reduced grand action: parameters file, static
 * down/up-weight, let-off, static-dip phases, energy conservation (key held) and
 * power balance (key driven), ballistic flight, the public action figures, built-in
 * profiles against the paper's figures, determinism. */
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

#include "profiles/action.h"
#include "action_testutil.h"
#include "testutil.h"

#define G VC_GRAVITY_M_PER_S2

/* data/actions/grand.ini holds every parameter, with the built-in values. */
static void test_ini_matches_defaults(void **state)
{
    (void)state;
    vc_action_params def, p;
    vc_action_params_default(&def);
    vc_action_params_default(&p);
    /* the grand's fields (before the PZM's) must all come from the file */
    const size_t n_grand = offsetof(vc_action_params, pzm) / sizeof(double);
    double *d = (double *)&p;
    for (size_t i = 0; i < n_grand; i++)
        d[i] = NAN;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_action_load("data/actions/grand.ini", &p, &err);
    if (st != VC_OK)
        print_message("%s:%d: %s\n", err.file, err.line, err.msg);
    assert_int_equal(st, VC_OK);
    assert_int_equal(p.kind, VC_ACTION_GRAND);
    const double *a = (const double *)&def, *b = (const double *)&p;
    for (size_t i = 0; i < n_grand; i++) {
        if (!(fabs(a[i] - b[i]) <= 1e-12 * fabs(a[i]))) {
            print_message("field %zu: default %.17g, file %.17g\n", i, a[i], b[i]);
            fail();
        }
    }
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_ini_rejects(void **state)
{
    (void)state;
    char path[] = "/tmp/vc_act_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    vc_action_params p;
    vc_error err;
    struct {
        const char *text;
        int line;
        const char *what;
    } cases[] = {
        {"[hammer]\nmass = 10 g\nmas = 3 g\n", 3, "unknown key"},
        {"[hammer]\nmass = 10 g\n[hamer]\nmass = 3 g\n", 4, "unknown section"},
        {"[hammer]\nmass = 10 mm\n", 2, "hammer.mass"},
        {"[jack]\nletoff = 50 mm\n", 0, "letoff"},
        {"[hammer]\nmass = -1 g\n", 0, "hammer.mass"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        write_text(path, cases[i].text);
        vc_action_params_default(&p);
        vc_error_clear(&err);
        assert_int_equal(vc_action_load(path, &p, &err), VC_ERR_INPUT);
        assert_int_equal(err.line, cases[i].line);
        if (!strstr(err.msg, cases[i].what)) {
            print_message("case %zu: '%s' lacks '%s'\n", i, err.msg, cases[i].what);
            fail();
        }
    }
    unlink(path);
    assert_int_equal(vc_action_load("/nonexistent.ini", &p, &err), VC_ERR_IO);
}

static void test_keymotion(void **state)
{
    (void)state;
    vc_keymotion km;
    vc_keymotion_init(&km);
    assert_int_equal(vc_keymotion_move_to(&km, 0.01, 0.3, 0.004, 0.003, NULL), VC_OK);
    assert_int_equal(vc_keymotion_add(&km, 0.05, 0.0, NULL), VC_OK);
    assert_int_equal(vc_keymotion_move_to(&km, 0.004, 0.1, 0.01, 0.01, NULL), VC_OK);
    double x, v, a, t_end = vc_keymotion_end(&km);
    vc_keymotion_eval(&km, t_end + 1.0, &x, &v, &a);
    assert_true(fabs(x - 0.004) < 1e-15);
    assert_true(v == 0.0 && a == 0.0);
    /* v is the derivative of x and a of v (central differences, h = 1 us) */
    const double h = 1e-6;
    for (double t = 1e-4; t < t_end; t += 7.3e-4) {
        double x0, v0, a0, x1, v1, a1;
        vc_keymotion_eval(&km, t, &x, &v, &a);
        vc_keymotion_eval(&km, t - h, &x0, &v0, &a0);
        vc_keymotion_eval(&km, t + h, &x1, &v1, &a1);
        assert_true(fabs((x1 - x0) / (2 * h) - v) < 1e-6);
        assert_true(fabs((v1 - v0) / (2 * h) - a) < 1e-2 * (1.0 + fabs(a)));
    }
    vc_error err;
    assert_int_equal(vc_keymotion_add(&km, 0.0, 0.0, &err), VC_ERR_INPUT);
}

/* Public figures: static down-weight about 50 g and up-weight about 25 g at the key
 * front. Bands +-5 g (the spread of regulated grands, and the model's ripple). */
static void test_static_weights(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    double dw, uw;
    assert_int_equal(vc_action_static_weights(&p, 0.0015, 0.0035, &dw, &uw, NULL), VC_OK);
    print_message("# down-weight %.2f g, up-weight %.2f g\n", 1e3 * dw, 1e3 * uw);
    assert_true(dw > 0.045 && dw < 0.055);
    assert_true(uw > 0.020 && uw < 0.030);
    /* friction off: no hysteresis (within the ripple, 1 g) */
    p.h_friction_Nm = p.w_friction_Nm = p.key_friction_N = 0.0;
    assert_int_equal(vc_action_static_weights(&p, 0.0015, 0.0035, &dw, &uw, NULL), VC_OK);
    assert_true(fabs(dw - uw) < 0.001);
}

/* The jack escapes where the hammer stands at the set let-off distance: a static
 * dip, for three settings; +-0.25 mm (felt compression under the harsh-point load). */
static void test_letoff(void **state)
{
    (void)state;
    double settings[] = {0.0015, 0.0018, 0.0025};
    for (int i = 0; i < 3; i++) {
        vc_action_params p;
        vc_action_params_default(&p);
        p.letoff_m = settings[i];
        vc_gen_opts o;
        vc_gen_opts_default(&o);
        vc_action_result *r = NULL;
        assert_int_equal(vc_profile_generate(VC_PROFILE_STATIC_DIP, &p, &o, &r, NULL), VC_OK);
        assert_int_equal(r->ev.n_letoff, 1);
        print_message("# let-off set %.2f mm, seen %.3f mm\n", 1e3 * settings[i],
                      1e3 * r->ev.d_letoff[0]);
        assert_true(fabs(r->ev.d_letoff[0] - settings[i]) < 2.5e-4);
        assert_int_equal(r->ev.n_strike, 0); /* a slow press never reaches the string */
        vc_action_result_free(&r);
    }
}

/* Static dip (Fig. 23): A setting in motion, B the damper from 4 mm, C the harsh
 * point just before let-off, D the key bed from 9.5 mm. */
static void test_static_dip_phases(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_action_result *r = NULL;
    assert_int_equal(vc_profile_generate(VC_PROFILE_STATIC_DIP, &p, NULL, &r, NULL), VC_OK);
    const vc_profile *pr = r->profile;
    double sumA = 0, sumB = 0, peakC = 0, after = 0, bottom = 0, x_lo = 0, x_max = 0;
    double x_c_peak = 0;
    int nA = 0, nB = 0, nAfter = 0;
    for (int i = 0; i < pr->n; i++)
        if (fabs(pr->t_s[i] - r->ev.t_letoff[0]) < 0.6 * pr->dt_s)
            x_lo = r->x_front_m[i];
    for (int i = 0; i < pr->n; i++) {
        if (pr->v_m_per_s[i] <= 1e-6)
            continue;
        double X = r->x_front_m[i], F = r->F_front_N[i];
        if (X > 0.001 && X < 0.0035) {
            sumA += F;
            nA++;
        } else if (X > 0.0045 && X < x_lo - 0.001) {
            sumB += F;
            nB++;
        } else if (X > x_lo - 0.0008 && X <= x_lo && F > peakC) {
            peakC = F;
            x_c_peak = X;
        } else if (X > x_lo + 0.0003 && X < p.key_bottom_m - 0.0002) {
            after += F;
            nAfter++;
        }
        if (X > x_max) {
            x_max = X;
            bottom = F;
        }
    }
    assert_true(nA > 10 && nB > 10 && nAfter > 3);
    double fA = sumA / nA, fB = sumB / nB, fAfter = after / nAfter;
    print_message("# phase A %.3f N, B %.3f N, C peak %.3f N at %.2f mm, after %.3f N, key bed %.2f N; damper at %.3f s\n",
                  fA, fB, peakC, 1e3 * x_lo, fAfter, bottom, r->ev.t_damper);
    /* the damper adds its weight at the front: m_d g r_d / L_f = 0.157 N (+-40 %) */
    double dmp = p.d_mass_kg * G * p.d_arm_m / p.key_front_arm_m;
    assert_true(fabs((fB - fA) - dmp) < 0.4 * dmp);
    assert_true(peakC > fB + 0.3);        /* harsh point */
    assert_true(fAfter < peakC - 0.3);    /* force falls after the escape */
    assert_true(x_lo > 0.008 && x_lo < p.key_bottom_m);
    /* C starts where the jack toe meets the button: 0.85 of the trip (action.c,
     * U_RELEASE) before the let-off in jack-top travel, which is 0.7 of the key-front
     * dip (capstan 125/250 times wippen 84/60), so 0.61 mm of dip; +-0.1 mm for the
     * felts' compression under the harsh-point load. The harsh-point peak lies in C. */
    assert_int_equal(r->ev.n_trip, 1);
    double x_trip = 0.0;
    for (int i = 0; i < pr->n; i++)
        if (fabs(pr->t_s[i] - r->ev.t_trip[0]) < 0.6 * pr->dt_s)
            x_trip = r->x_front_m[i];
    double ratio = (p.key_capstan_arm_m / p.key_front_arm_m) * (p.w_jack_arm_m / p.w_capstan_arm_m);
    double c_len = 0.85 * p.trip_m / ratio;
    print_message("# phase C from %.3f mm to let-off %.3f mm (expected length %.3f mm)\n",
                  1e3 * x_trip, 1e3 * x_lo, 1e3 * c_len);
    assert_true(fabs((x_lo - x_trip) - c_len) < 1e-4);
    assert_true(x_c_peak > x_trip && x_c_peak <= x_lo);
    /* key bed: 0.5 mm of felt, K 0.5e-3^1.5 = 11 N */
    assert_true(bottom > 8.0);
    /* the damper starts lifting at 4 mm: t = 0.1 s + ramp + (4 mm - ramp distance) / v */
    double X_d, V_d, A_d;
    vc_keymotion km;
    vc_gen_opts o;
    vc_gen_opts_default(&o);
    assert_int_equal(vc_profile_kind_motion(VC_PROFILE_STATIC_DIP, &p, &o, &km, NULL), VC_OK);
    vc_keymotion_eval(&km, r->ev.t_damper, &X_d, &V_d, &A_d);
    assert_true(fabs(X_d - p.d_engage_m) < 3e-4);
    vc_action_result_free(&r);
}

/* No damping and no friction, key held at rest, hammer thrown up at 20 rad/s
 * (2.6 m/s at the head): the mechanical energy is conserved through the free
 * flight, the string contact and the landing on the jack (tolerance 1e-5 of the
 * kinetic energy at rtol 1e-9; the repetition spring is switched off because its
 * potential is not tracked). */
static void conservative(vc_action_params *p)
{
    vc_action_params_default(p);
    p->cap_alpha = p->jack_alpha = p->str_alpha = p->bc_alpha = p->d_alpha = 0.0;
    p->rail_alpha = 0.0;
    p->w_friction_Nm = p->h_friction_Nm = p->key_friction_N = 0.0;
    p->esc_friction = 0.0;
    p->rep_preload_N = p->rep_k = 0.0;
    p->rtol = 1e-10;
    p->atol = 1e-12;
}

static void test_energy_conservation(void **state)
{
    (void)state;
    vc_action_params p;
    conservative(&p);
    vc_keymotion km;
    vc_keymotion_init(&km);
    assert_int_equal(vc_keymotion_add(&km, 0.08, 0.0, NULL), VC_OK);
    double y0[6] = {0, 0, 0, 20.0, 0, 0};
    vc_action_result *r = vc_test_action_run(&p, &km, y0, 1e-5);
    assert_true(r->ev.n_strike >= 1);
    double ke = 0.5 * p.h_inertia * 400.0, dmax = vc_test_action_drift(r);
    print_message("# energy drift %.3g J of %.3g J kinetic (%d strikes, peak %.1f N)\n", dmax, ke,
                  r->ev.n_strike, r->ev.F_string_peak_N);
    assert_true(dmax < 1e-5 * ke);
    vc_action_result_free(&r);
}

/* Power balance with the key moving: no damping, no friction, so the action's
 * mechanical energy changes only by the work the key does on it,
 *     E(t) - E(0) = integral F_front_action V dt
 * (virtual work at the key front, action.c). A fast press to 5 mm (damper lifted
 * from 4 mm, hammer thrown off the jack when the key stops), a hold and the return;
 * below the let-off button, where the jack's release factor would add an untracked
 * potential. The work is integrated by the trapezoidal rule on the 10 us output,
 * whose error on the felt contacts' force pulses is small: measured 6.5e-6 of the
 * work's swing, 1e-4 allowed (leaving out the damper's share of the key's work would
 * miss 1.6e-4 J, 7e-3 of it). */
static void test_power_balance_driven(void **state)
{
    (void)state;
    vc_action_params p;
    conservative(&p);
    p.bc_hold_N = 0.0;
    vc_keymotion km;
    vc_test_press_hold_return(&km, 0.005, 0.2);
    vc_action_result *r = vc_test_action_run(&p, &km, NULL, 1e-5);
    assert_int_equal(r->ev.n_trip, 0);
    assert_true(r->ev.t_damper > 0.0);
    /* key-front speed from the coil's: v_front = v L_f / r_a */
    double swing, dmax;
    vc_test_action_work(r, r->profile->v_m_per_s, p.key_front_arm_m, p.key_actuator_arm_m,
                        &swing, &dmax);
    print_message("# driven key: work swing %.4g J, largest |dE - W| %.3g J\n", swing, dmax);
    assert_true(swing > 1e-3);
    assert_true(dmax < 1e-4 * swing);
    vc_action_result_free(&r);
}

/* Free flight is ballistic: with the string out of reach, a hammer thrown at
 * omega_0 from phi_0 (lifted 0.17 mm off the jack so no felt energy adds to the
 * throw) peaks where m g d (sin phi_max - sin phi_0) = I omega_0^2 / 2. */
static void test_ballistic_apex(void **state)
{
    (void)state;
    vc_action_params p;
    conservative(&p);
    p.h_blow_m = 0.12; /* string far away; phi_0 = -0.92 rad */
    p.letoff_m = 0.002;
    p.rep_drop_m = 0.003;
    vc_keymotion km;
    vc_keymotion_init(&km);
    assert_int_equal(vc_keymotion_add(&km, 0.2, 0.0, NULL), VC_OK);
    const double w0 = 8.0;
    const double lift = 0.01;
    double y0[6] = {0, 0, lift, w0, 0, 0};
    vc_action_sim_opts o;
    vc_action_sim_opts_default(&o);
    o.dt_s = 1e-5;
    vc_action_result *r = NULL;
    assert_int_equal(vc_action_simulate_from(&p, &km, y0, &o, &r, NULL), VC_OK);
    assert_int_equal(r->ev.n_strike, 0);
    double dmin = 1e9;
    for (int i = 0; i < r->profile->n; i++)
        if (r->hammer_dist_m[i] < dmin)
            dmin = r->hammer_dist_m[i];
    double Ls = p.h_strike_arm_m, phi0 = -p.h_blow_m / Ls + lift;
    double s = sin(phi0) + p.h_inertia * w0 * w0 / (2.0 * p.h_mass_kg * G * p.h_com_arm_m);
    double phimax = asin(s);
    double dpred = p.h_blow_m - Ls * (phimax - phi0 + lift);
    print_message("# apex: hammer-string %.4f mm, ballistic %.4f mm\n", 1e3 * dmin, 1e3 * dpred);
    /* sampled at 10 us near the apex (speed ~0): error far below 1 um */
    assert_true(fabs(dmin - dpred) < 2e-6);
    vc_action_result_free(&r);
}

/* Built-in profiles against the figures and Table 1 (R 10.78 ohm, Kf 32.7
 * N/A, 70 g coil: E_j within 30 %). */
static void test_builtin_figures(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    const double rk = 10.78 / (32.7 * 32.7);
    struct {
        vc_profile_kind kind;
        double duration, ej;
    } cases[] = {{VC_PROFILE_SOFT, 0.2, 0.036}, {VC_PROFILE_DOUBLE_BLOW, 0.5, 0.11}};
    for (int c = 0; c < 2; c++) {
        vc_action_result *r = NULL;
        assert_int_equal(vc_profile_generate(cases[c].kind, &p, NULL, &r, NULL), VC_OK);
        vc_profile_summary s;
        vc_profile_summarize(r->profile, 0.070, G, &s);
        double ej = rk * s.F_act_sq_integral_N2s;
        print_message("# %s: %.3f s, F peak %.1f N, E_j %.4f J (Table 1 %.3f J), %d strikes, %d catches\n",
                      vc_profile_kind_str(cases[c].kind), s.duration_s, s.F_peak_N, ej, cases[c].ej,
                      r->ev.n_strike, r->ev.n_catch);
        assert_true(fabs(s.duration_s - cases[c].duration) < 1e-9);
        assert_true(fabs(ej / cases[c].ej - 1.0) < 0.3);
        assert_true(s.F_peak_N > 10.0 && s.F_peak_N < 80.0);
        assert_true(s.v_peak_m_per_s <= 0.6 + 1e-9);
        int strikes = cases[c].kind == VC_PROFILE_SOFT ? 1 : 2;
        assert_int_equal(r->ev.n_strike, strikes);
        assert_int_equal(r->ev.n_letoff, strikes);
        assert_true(r->ev.n_catch >= strikes);
        for (int k = 0; k < strikes; k++)
            assert_true(r->ev.d_letoff[k] > 0.0 && r->ev.d_letoff[k] < 0.004);
        if (cases[c].kind == VC_PROFILE_DOUBLE_BLOW) {
            /* each strike's peak rises from below 10 % to the tens of newtons in < 20 ms */
            const vc_profile *pr = r->profile;
            double t_split = 0.5 * (r->ev.t_strike[0] + r->ev.t_strike[1]);
            for (int k = 0; k < 2; k++) {
                double pk = 0.0, t_pk = 0.0;
                for (int i = 0; i < pr->n; i++) {
                    int in = k == 0 ? pr->t_s[i] < t_split : pr->t_s[i] >= t_split;
                    if (in && pr->F_N[i] > pk) {
                        pk = pr->F_N[i];
                        t_pk = pr->t_s[i];
                    }
                }
                double t_low = t_pk;
                for (int i = (int)(t_pk / pr->dt_s); i > 0 && pr->F_N[i] > 0.1 * pk; i--)
                    t_low = pr->t_s[i];
                print_message("#   strike %d: peak %.1f N at %.4f s, rise %.1f ms\n", k + 1, pk,
                              t_pk, 1e3 * (t_pk - t_low));
                assert_true(pk > 20.0);
                assert_true(t_pk - t_low < 0.020);
            }
        }
        vc_action_result_free(&r);
    }
}

/* The public figures for a grand action, measured on the model (the table
 * is printed for docs/profiles.md): key dip about 10 mm, static down-weight about
 * 50 g and up-weight about 25 g at the front (+-5 g), let-off 1.5-2 mm, hammer about
 * 10 g (its inertia about the flange, referred to the striking point, I / L_s^2,
 * within 15 % of its mass: a head-heavy hammer), and key speeds up to 0.6 m/s: a
 * struck and a pressed key at 0.6 m/s reach that speed at the front (to the 0.5 %
 * that 0.1 ms samples of the 3 ms stop can miss), strike the string once, and a
 * struck key at 0.6 m/s pushes harder than the soft profile's 0.3 m/s. Let-off is a
 * static regulation figure; played, the jack escapes at the same wippen position but
 * with the felts compressed by the push, so the hammer is then up to 0.5 mm further
 * from the string (measured 2.2 mm struck at 0.6 m/s). */
static void test_public_figures(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_action_result *r = NULL;
    assert_int_equal(vc_profile_generate(VC_PROFILE_STATIC_DIP, &p, NULL, &r, NULL), VC_OK);
    double dip = 0.0;
    for (int i = 0; i < r->profile->n; i++)
        dip = r->x_front_m[i] > dip ? r->x_front_m[i] : dip;
    assert_int_equal(r->ev.n_letoff, 1);
    double letoff = r->ev.d_letoff[0];
    vc_action_result_free(&r);
    double dw, uw;
    assert_int_equal(vc_action_static_weights(&p, 0.0015, 0.0035, &dw, &uw, NULL), VC_OK);
    double m_eq = p.h_inertia / (p.h_strike_arm_m * p.h_strike_arm_m);
    print_message("# figure           target        measured\n");
    print_message("# key dip          ~10 mm        %.2f mm\n", 1e3 * dip);
    print_message("# down-weight      ~50 g         %.1f g\n", 1e3 * dw);
    print_message("# up-weight        ~25 g         %.1f g\n", 1e3 * uw);
    print_message("# let-off          1.5-2 mm      %.2f mm\n", 1e3 * letoff);
    print_message("# hammer           ~10 g         %.1f g (I/L_s^2 %.2f g)\n", 1e3 * p.h_mass_kg,
                  1e3 * m_eq);
    assert_true(fabs(dip - 0.010) < 1e-9);
    assert_true(fabs(dw - 0.050) < 0.005 && fabs(uw - 0.025) < 0.005);
    assert_true(letoff >= 0.0015 && letoff <= 0.0020);
    assert_true(fabs(p.h_mass_kg - 0.010) < 1e-12);
    assert_true(fabs(m_eq / p.h_mass_kg - 1.0) < 0.15);

    vc_touch touches[2] = {VC_TOUCH_STRUCK, VC_TOUCH_PRESSED};
    double F_struck = 0.0;
    for (int k = 0; k < 2; k++) {
        vc_gen_opts o;
        vc_gen_opts_default(&o);
        o.touch = touches[k];
        o.velocity_m_per_s = 0.6;
        assert_int_equal(vc_profile_generate(VC_PROFILE_CUSTOM, &p, &o, &r, NULL), VC_OK);
        vc_profile_summary s;
        vc_profile_summarize(r->profile, 0.070, G, &s);
        double v_front = s.v_peak_m_per_s * p.key_front_arm_m / p.key_actuator_arm_m;
        print_message("# key speed        0.6 m/s       %.3f m/s %s: let-off %.2f mm, hammer %.2f m/s, F peak %.1f N\n",
                      v_front, vc_touch_str(touches[k]), 1e3 * r->ev.d_letoff[0],
                      r->ev.v_strike[0], s.F_peak_N);
        assert_true(fabs(v_front / 0.6 - 1.0) < 0.005); /* 0.1 ms samples of the stop */
        assert_int_equal(r->ev.n_letoff, 1);
        assert_true(fabs(r->ev.d_letoff[0] - letoff) < 0.0005);
        assert_int_equal(r->ev.n_strike, 1);
        if (touches[k] == VC_TOUCH_STRUCK)
            F_struck = s.F_peak_N;
        vc_action_result_free(&r);
    }
    assert_int_equal(vc_profile_generate(VC_PROFILE_SOFT, &p, NULL, &r, NULL), VC_OK);
    vc_profile_summary s;
    vc_profile_summarize(r->profile, 0.070, G, &s);
    assert_true(F_struck > s.F_peak_N);
    vc_action_result_free(&r);
}

static void test_spring_escapement(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_gen_opts o;
    vc_gen_opts_default(&o);
    vc_action_result *r = NULL;
    assert_int_equal(vc_profile_generate(VC_PROFILE_SPRING_ESCAPEMENT, &p, &o, &r, NULL), VC_OK);
    assert_int_equal(r->ev.n_letoff, 2);
    const vc_profile *pr = r->profile;
    int connected = 1;
    for (int i = 0; i < pr->n; i++) {
        double x = pr->x_m[i];
        if (connected && x >= o.spring_escape_m)
            connected = 0;
        else if (!connected && x <= 0.2 * o.spring_escape_m)
            connected = 1;
        double want = connected ? o.spring_k_N_per_m * x : 0.0;
        assert_true(fabs(pr->F_N[i] - want) < 1e-12);
    }
    vc_action_result_free(&r);
}

/* Same input, same bytes: two runs and two files are identical. */
static void test_determinism(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_gen_opts o;
    vc_gen_opts_default(&o);
    o.touch = VC_TOUCH_PRESSED;
    o.velocity_m_per_s = 0.5;
    vc_action_result *a = NULL, *b = NULL;
    assert_int_equal(vc_profile_generate(VC_PROFILE_CUSTOM, &p, &o, &a, NULL), VC_OK);
    assert_int_equal(vc_profile_generate(VC_PROFILE_CUSTOM, &p, &o, &b, NULL), VC_OK);
    assert_int_equal(a->profile->n, b->profile->n);
    size_t sz = (size_t)a->profile->n * sizeof(double);
    assert_memory_equal(a->profile->F_N, b->profile->F_N, sz);
    assert_memory_equal(a->profile->x_m, b->profile->x_m, sz);
    char pa[] = "/tmp/vc_det_aXXXXXX", pb[] = "/tmp/vc_det_bXXXXXX";
    int fa = mkstemp(pa), fb = mkstemp(pb);
    assert_true(fa >= 0 && fb >= 0);
    close(fa);
    close(fb);
    assert_int_equal(vc_profile_write(a->profile, pa, "det", NULL), VC_OK);
    assert_int_equal(vc_profile_write(b->profile, pb, "det", NULL), VC_OK);
    long n = vc_test_same_bytes(pa, pb);
    assert_true(n > 1000);
    unlink(pa);
    unlink(pb);
    vc_action_result_free(&a);
    vc_action_result_free(&b);
    vc_action_result_free(&b);
}

/* The shipped profiles are what the generator makes now. Compared through their
 * figures, not sample by sample: the contacts make the dynamics sensitive, so a
 * last-bit change (another optimisation level, another libm) moves individual
 * samples of a rebounding hammer by up to 0.5 N while the figures move by well under
 * 1 % (measured: -O2 against the -O1 sanitiser build). Kinematics are closed forms
 * and match to 1e-12 m. Tolerances: integral of F_act^2 and RMS 2 %, peak 3 %. */
static void test_shipped_profiles(void **state)
{
    (void)state;
    const char *files[] = {"data/profiles/soft.csv", "data/profiles/double-blow.csv",
                           "data/profiles/static-dip.csv", "data/profiles/spring-escapement.csv"};
    vc_profile_kind kinds[] = {VC_PROFILE_SOFT, VC_PROFILE_DOUBLE_BLOW, VC_PROFILE_STATIC_DIP,
                               VC_PROFILE_SPRING_ESCAPEMENT};
    vc_action_params p;
    vc_action_params_default(&p);
    for (int k = 0; k < 4; k++) {
        vc_profile *f = NULL;
        vc_error err;
        vc_error_clear(&err);
        if (vc_profile_load(files[k], NULL, &f, &err) != VC_OK) {
            print_message("%s: %s\n", files[k], err.msg);
            fail();
        }
        vc_action_result *r = NULL;
        assert_int_equal(vc_profile_generate(kinds[k], &p, NULL, &r, NULL), VC_OK);
        vc_test_profile_matches(files[k], f, r->profile, 1e-12);
        vc_profile_free(&f);
        vc_action_result_free(&r);
    }
}

/* The attachment point only converts: a coil at the key front (arm L_f) sees twice
 * the stroke and half the force of one at the capstan (arm L_f / 2), sample by sample. */
static void test_actuator_arm(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_action_result *a = NULL, *b = NULL;
    assert_int_equal(vc_profile_generate(VC_PROFILE_SOFT, &p, NULL, &a, NULL), VC_OK);
    double ratio = p.key_front_arm_m / p.key_actuator_arm_m;
    p.key_actuator_arm_m = p.key_front_arm_m;
    assert_int_equal(vc_profile_generate(VC_PROFILE_SOFT, &p, NULL, &b, NULL), VC_OK);
    assert_int_equal(a->profile->n, b->profile->n);
    for (int i = 0; i < a->profile->n; i++) {
        assert_true(fabs(b->profile->F_N[i] * ratio - a->profile->F_N[i]) <=
                    1e-12 * (1.0 + fabs(a->profile->F_N[i])));
        assert_true(fabs(b->profile->x_m[i] - ratio * a->profile->x_m[i]) <= 1e-15);
        assert_true(fabs(b->profile->a_m_per_s2[i] - ratio * a->profile->a_m_per_s2[i]) <=
                    1e-12 * (1.0 + fabs(b->profile->a_m_per_s2[i])));
    }
    vc_action_result_free(&a);
    vc_action_result_free(&b);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ini_matches_defaults),
        cmocka_unit_test(test_ini_rejects),
        cmocka_unit_test(test_keymotion),
        cmocka_unit_test(test_static_weights),
        cmocka_unit_test(test_letoff),
        cmocka_unit_test(test_static_dip_phases),
        cmocka_unit_test(test_energy_conservation),
        cmocka_unit_test(test_power_balance_driven),
        cmocka_unit_test(test_ballistic_apex),
        cmocka_unit_test(test_builtin_figures),
        cmocka_unit_test(test_public_figures),
        cmocka_unit_test(test_spring_escapement),
        cmocka_unit_test(test_actuator_arm),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_shipped_profiles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
