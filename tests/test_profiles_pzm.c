/* test_profiles_pzm.c - Stein's Prellzungenmechanik (profiles/action_pzm.c) and the
 * parts the actions share: the parameters file and its kind, energy conservation
 * (key held) and power balance (key driven) with damping off, the falling-mass key's
 * own balance, reproducible generation, the falling-mass events and the regulation
 * slope against seed 001 (4.2), the grand's forte timing against seed 001 (4.1.5-6). */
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

static void load_stein(vc_action_params *p)
{
    vc_action_params_default(p);
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_action_load("data/actions/stein.ini", p, &err);
    if (st != VC_OK)
        print_message("%s:%d: %s\n", err.file, err.line, err.msg);
    assert_int_equal(st, VC_OK);
    assert_int_equal(p->kind, VC_ACTION_PZM);
}

/* stein.ini holds every PZM parameter, with the built-in values of
 * vc_action_params_default_pzm (compared field by field as doubles). */
static void test_ini_matches_defaults(void **state)
{
    (void)state;
    vc_action_params def, p;
    vc_action_params_default_pzm(&def);
    load_stein(&p);
    const size_t n = offsetof(vc_action_params, kind) / sizeof(double);
    const double *a = (const double *)&def, *b = (const double *)&p;
    for (size_t i = 0; i < n; i++) {
        if (!(fabs(a[i] - b[i]) <= 1e-12 * fabs(a[i]))) {
            print_message("field %zu: default %.17g, file %.17g\n", i, a[i], b[i]);
            fail();
        }
    }
}

static const char *write_tmp(const char *text)
{
    static char path[64];
    snprintf(path, sizeof path, "/tmp/vc_pzm_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, text, strlen(text)), (long)strlen(text));
    close(fd);
    return path;
}

/* The kind must come first and be known; keys of the other kind are refused. */
static void test_kind_rejects(void **state)
{
    (void)state;
    const char *bad[] = {
        "[key]\ndip = 5 mm\n[action]\nkind = pzm\n", /* kind after a key */
        "[action]\nkind = upright\n",                /* unknown kind */
        "[action]\nkind = pzm\n[wippen]\ninertia = 1e-5 kg m2\n", /* a grand section */
        "[action]\nkind = pzm\n[hammer]\nroller_arm = 17 mm\n",   /* a grand key */
        "[action]\nkind = pzm\n[pawl]\nedge = 0 mm\n",           /* must be > 0 */
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *path = write_tmp(bad[i]);
        vc_action_params p;
        vc_action_params_default(&p);
        vc_error err;
        vc_error_clear(&err);
        assert_int_equal(vc_action_load(path, &p, &err), VC_ERR_INPUT);
        print_message("# %s\n", err.msg);
        unlink(path);
    }
    /* a partial PZM file starts from the PZM's defaults */
    const char *path = write_tmp("[action]\nkind = pzm\n[pawl]\nstop_shift = -0.5 mm\n");
    vc_action_params p;
    vc_action_params_default(&p);
    assert_int_equal(vc_action_load(path, &p, NULL), VC_OK);
    unlink(path);
    assert_int_equal(p.kind, VC_ACTION_PZM);
    assert_true(fabs(p.pzm.stop_shift_m + 5e-4) < 1e-15);
    assert_true(fabs(p.key_dip_m - 0.0047) < 1e-15);
}

/* No damping, no friction (the pawl's spring branch out of reach: preload 1 kN). */
static void conservative(vc_action_params *p)
{
    load_stein(p);
    p->pzm.loop_alpha = p->pzm.lip_alpha = p->str_alpha = 0.0;
    p->pzm.lip_mu = 0.0;
    p->h_friction_Nm = p->key_friction_N = 0.0;
    p->pzm.spring_preload_N = 1e3;
    p->rtol = 1e-10;
    p->atol = 1e-12;
}

/* Key held at rest, hammer thrown up at 25 rad/s (2.75 m/s at the head): the energy
 * is conserved through the flight, the string contact and the landings on the loop
 * (1e-5 of the kinetic energy). */
static void test_energy_conservation(void **state)
{
    (void)state;
    vc_action_params p;
    conservative(&p);
    vc_keymotion km;
    vc_keymotion_init(&km);
    assert_int_equal(vc_keymotion_add(&km, 0.12, 0.0, NULL), VC_OK);
    double y0[2] = {0.0, 25.0};
    vc_action_result *r = vc_test_action_run(&p, &km, y0, 1e-5);
    assert_true(r->ev.n_strike >= 1);
    double ke = 0.5 * p.h_inertia * 625.0, dmax = vc_test_action_drift(r);
    /* the loop took the hammer back at least once */
    int loop = 0;
    for (int k = 0; k < r->contacts.n; k++)
        if (!strcmp(r->contacts.names[r->contacts.iv[k].contact], "hammer-loop") &&
            r->contacts.iv[k].t_on_s > 0.0)
            loop++;
    print_message("# PZM energy drift %.3g J of %.3g J kinetic (%d strikes, %d landings)\n", dmax,
                  ke, r->ev.n_strike, loop);
    assert_true(loop >= 1);
    assert_true(dmax < 1e-5 * ke);
    vc_action_result_free(&r);
}

/* Key driven: E(t) - E(0) = integral F_front_action V dt (virtual work at the key
 * front). A press to 3.5 mm at 0.03 m/s (the beak on the lip, 0.5 mm of overhang left so
 * the corner factor stays 1), a hold and the return: the hammer is thrown off the
 * lip when the key stops and lands back on it. Trapezoidal work on the 10 us output;
 * 1e-4 of the work's swing allowed. */
static void test_power_balance_driven(void **state)
{
    (void)state;
    vc_action_params p;
    conservative(&p);
    vc_keymotion km;
    vc_test_press_hold_return(&km, 0.0035, 0.03);
    vc_action_result *r = vc_test_action_run(&p, &km, NULL, 1e-5);
    assert_int_equal(r->ev.n_strike, 0);
    int lip = 0;
    for (int k = 0; k < r->contacts.n; k++)
        if (!strcmp(r->contacts.names[r->contacts.iv[k].contact], "beak-pawl lip"))
            lip++;
    double swing, dmax;
    vc_test_action_work(r, r->v_front_m_per_s, 1.0, 1.0, &swing, &dmax);
    print_message("# PZM driven: %d lip contacts, work swing %.4g J, largest |dE - W| %.3g J\n", lip,
                  swing, dmax);
    assert_true(lip >= 1);
    assert_true(swing > 1e-4);
    assert_true(dmax < 1e-4 * swing);
    vc_action_result_free(&r);
}

/* Falling mass on the conservative PZM (overhang 5 mm, so the beak never reaches the
 * lip's corner): the mass's loss of potential energy equals the key's and the mass's
 * kinetic energy plus the action's energy gain, at every sample before the key bed
 * (checks the engine's falling-mass key, its solve for the key acceleration with the
 * hammer hinged on the key, and the moving-pivot hammer energy). */
static void test_mass_key_energy(void **state)
{
    (void)state;
    vc_action_params p;
    conservative(&p);
    p.key_bottom_m = p.key_dip_m; /* keep the key bed out of reach before 4.7 mm */
    p.pzm.overlap_m = 5e-3;
    vc_keymotion km;
    vc_keymotion_init(&km);
    assert_int_equal(vc_keymotion_add(&km, 0.045, 0.0, NULL), VC_OK);
    vc_action_sim_opts o;
    vc_action_sim_opts_default(&o);
    o.dt_s = 1e-5;
    o.mass_kg = 0.4;
    o.mass_t_s = 0.005;
    vc_action_result *r = NULL;
    assert_int_equal(vc_action_simulate(&p, &km, &o, &r, NULL), VC_OK);
    double M = p.key_inertia / (p.key_front_arm_m * p.key_front_arm_m) + o.mass_kg;
    double dmax = 0.0, Emax = 0.0;
    int used = 0;
    for (int i = 0; i < r->profile->n; i++) {
        double X = r->x_front_m[i], V = r->v_front_m_per_s[i];
        if (X > 0.99 * p.key_dip_m || i * o.dt_s < o.mass_t_s)
            continue;
        /* the key-rest felt is left at X > its 0.1 um preload compression */
        double lhs = o.mass_kg * G * X;
        double rhs = 0.5 * M * V * V + (r->energy_J[i] - r->energy_J[0]);
        double d = fabs(lhs - rhs);
        dmax = d > dmax ? d : dmax;
        Emax = lhs > Emax ? lhs : Emax;
        used++;
    }
    print_message("# falling mass: %d samples, mg X up to %.4g J, largest imbalance %.3g J\n", used,
                  Emax, dmax);
    assert_true(used > 1000);
    assert_true(Emax > 0.015);
    assert_true(dmax < 1e-3 * Emax);
    vc_action_result_free(&r);
}

static vc_action_result *gen(const vc_action_params *p, vc_touch touch, double v)
{
    vc_gen_opts o;
    vc_gen_opts_default(&o);
    o.touch = touch;
    o.velocity_m_per_s = v;
    vc_action_result *r = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_profile_generate(VC_PROFILE_CUSTOM, p, &o, &r, &err);
    if (st != VC_OK)
        print_message("%s\n", err.msg);
    assert_int_equal(st, VC_OK);
    return r;
}

/* The falling mass on the grand (the touch is the engine's, for either action): the
 * 400 g mass lets off and strikes, the key-bed felt stops the key within 1 mm past the
 * full dip (measured 10.79 mm: 1.3 mm of felt, 46 N at the front), and just after the
 * release, while the key-rest felt still carries the rest load it was preloaded with,
 * the key accelerates at (m g - f tanh(V / (omega_eps L_f))) / (m + I / L_f^2), f the
 * key's pin friction, the grand's action being independent of the key's acceleration
 * (within 0.5 %, 0.1 ms after the release). */
static void test_grand_mass(void **state)
{
    (void)state;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_action_result *r = gen(&p, VC_TOUCH_MASS, 0.6);
    assert_true(r->ev.n_letoff >= 1 && r->ev.n_strike >= 1);
    assert_true(r->ev.t_keybottom > 0.0);
    double xmax = 0.0;
    for (int i = 0; i < r->profile->n; i++)
        xmax = r->x_front_m[i] > xmax ? r->x_front_m[i] : xmax;
    assert_true(xmax > p.key_bottom_m && xmax < p.key_dip_m + 1e-3);
    double M = 0.4 + p.key_inertia / (p.key_front_arm_m * p.key_front_arm_m);
    int i = (int)((0.005 + 1e-4) / r->profile->dt_s + 0.5);
    double A = r->profile->a_m_per_s2[i] * p.key_front_arm_m / p.key_actuator_arm_m;
    double V = r->v_front_m_per_s[i];
    double Ap = (0.4 * G - p.key_friction_N * tanh(V / (p.omega_eps * p.key_front_arm_m))) / M;
    print_message("# grand, 400 g: key acceleration %.4f m/s2 after 0.1 ms (predicted %.4f), "
                  "bottom %.2f mm, %d strikes\n",
                  A, Ap, 1e3 * xmax, r->ev.n_strike);
    assert_true(fabs(A / Ap - 1.0) < 5e-3);
    vc_action_result_free(&r);
}

/* The same call twice gives the same samples, bit for bit (mass and struck). */
static void test_reproducible(void **state)
{
    (void)state;
    vc_action_params p;
    load_stein(&p);
    vc_touch touches[2] = {VC_TOUCH_MASS, VC_TOUCH_STRUCK};
    for (int k = 0; k < 2; k++) {
        vc_action_result *a = gen(&p, touches[k], 0.6), *b = gen(&p, touches[k], 0.6);
        assert_int_equal(a->profile->n, b->profile->n);
        size_t sz = (size_t)a->profile->n * sizeof(double);
        assert_memory_equal(a->profile->x_m, b->profile->x_m, sz);
        assert_memory_equal(a->profile->F_N, b->profile->F_N, sz);
        assert_memory_equal(a->profile->a_m_per_s2, b->profile->a_m_per_s2, sz);
        assert_int_equal(a->contacts.n, b->contacts.n);
        assert_true(a->ev.n_strike >= 1);
        vc_action_result_free(&a);
        vc_action_result_free(&b);
    }
}

static const vc_action_interval *first_of(const vc_action_result *r, const char *name, double after)
{
    for (int k = 0; k < r->contacts.n; k++)
        if (!strcmp(r->contacts.names[r->contacts.iv[k].contact], name) &&
            r->contacts.iv[k].t_on_s > after)
            return &r->contacts.iv[k];
    return NULL;
}

/* The 400 g falling mass (seed 001 4.2.2, Fig. 11 left) against seed 001's figures,
 * times from the impact (peak head deceleration):
 *   beak meets the pawl   seed -14 ms; here -21.3: allowed -24 to -12
 *   escape (lip lost)     seed  -1 ms; here -2.1:  allowed -3 to -0.3
 *   key bottom            seed  +2 ms; here +4.1:  allowed 0 to +5
 *   release to impact     seed  33 ms; here 40.6:  allowed 28 to 45
 * The longer lift phase: our hammer weighs ~0.2 kg at the key front (4 g at a lever
 * of ~9), so the mass slows more than seed 001's "marginal" effect (its masses are
 * not given). Also: the head barely moves before the beak meets the lip (< 5 % of
 * its strike speed), the escape is 2.5 mm from the string (the regulation, 0.3 mm
 * allowed), and the held key keeps the beak on the pawl's vertical face. */
static void test_mass_events(void **state)
{
    (void)state;
    vc_action_params p;
    load_stein(&p);
    vc_action_result *r = gen(&p, VC_TOUCH_MASS, 0.6);
    const vc_action_events *ev = &r->ev;
    assert_true(ev->t_impact > 0.0 && ev->t_escape > 0.0 && ev->t_keybottom > 0.0);
    const vc_action_interval *lip = first_of(r, "beak-pawl lip", 0.0);
    assert_non_null(lip);
    double t0 = ev->t_impact;
    double lip_ms = 1e3 * (lip->t_on_s - t0), es_ms = 1e3 * (ev->t_escape - t0);
    double kb_ms = 1e3 * (ev->t_keybottom - t0), rel_ms = 1e3 * (t0 - 0.005);
    double vmax = 0.0;
    for (int i = 0; i < r->profile->n && i * r->profile->dt_s < lip->t_on_s; i++)
        vmax = fabs(r->v_hammer_m_per_s[i]) > vmax ? fabs(r->v_hammer_m_per_s[i]) : vmax;
    print_message("# mass 400 g: lip %.2f ms, escape %.2f ms at %.2f mm, key bottom %.2f ms, "
                  "release %.1f ms before, head %.3f m/s before the lip, %.2f m/s at the string\n",
                  lip_ms, es_ms, 1e3 * ev->d_escape_m, kb_ms, rel_ms, vmax, ev->v_strike[0]);
    assert_true(lip_ms > -24.0 && lip_ms < -12.0);
    assert_true(es_ms > -3.0 && es_ms < -0.3);
    assert_true(kb_ms > 0.0 && kb_ms < 5.0);
    assert_true(rel_ms > 28.0 && rel_ms < 45.0);
    assert_true(vmax < 0.05 * ev->v_strike[0]);
    assert_true(fabs(ev->d_escape_m - 2.5e-3) < 3e-4);
    const vc_action_interval *face = first_of(r, "beak-pawl face", ev->t_escape - 1e-9);
    assert_non_null(face);
    assert_true(face->t_off_s > 0.19); /* held till the end (0.2 s) */
    vc_action_result_free(&r);
}

/* Seed 001 4.2.1 (Fig. 10 left): 1 mm of pawl stop moves the escapement height by
 * about 2 cm, and the action works over a narrow range. The lumped geometry puts
 * (strike_arm + beak_arm) / escape_arm = 20 (stein.ini, derived); the simulated
 * escapes (falling mass, lip compression, key slowing) must keep the slope within
 * 18-22 and linear (each point within 0.5 mm of the fit). The range: the beak misses
 * the lip beyond -1.16 mm (overhang gone) and the hammer meets the string before it
 * escapes from about +0.12 mm; -1.13 mm still plays, slower at the string (seed 001:
 * "hits the strings with less force"). */
static void test_regulation_slope(void **state)
{
    (void)state;
    vc_action_params p;
    load_stein(&p);
    const double sh[] = {-1.3e-3, -1.13e-3, -0.75e-3, -0.5e-3, -0.25e-3, 0.0, 0.05e-3, 0.2e-3};
    enum { N = (int)(sizeof sh / sizeof sh[0]) };
    vc_pzm_regulation_row rows[N];
    assert_int_equal(vc_action_pzm_regulation(&p, 0.4, sh, N, rows, NULL), VC_OK);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (int i = 0; i < N; i++) {
        print_message("# stop %+.2f mm: escape %.2f mm, %.2f m/s, %s\n", 1e3 * rows[i].shift_m,
                      1e3 * rows[i].d_escape_m, rows[i].v_strike_m_per_s,
                      rows[i].works ? "works" : "fails");
        if (i >= 1 && i <= 6) {
            assert_true(rows[i].works);
            sx += sh[i];
            sy += rows[i].d_escape_m;
            sxx += sh[i] * sh[i];
            sxy += sh[i] * rows[i].d_escape_m;
            m++;
        }
    }
    double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx), icpt = (sy - slope * sx) / m;
    print_message("# regulation slope %.2f mm/mm (seed 001: ~20)\n", -slope);
    assert_true(-slope > 18.0 && -slope < 22.0);
    for (int i = 1; i <= 6; i++)
        assert_true(fabs(rows[i].d_escape_m - (icpt + slope * sh[i])) < 5e-4);
    assert_false(rows[0].works);
    assert_false(rows[N - 1].works);
    assert_true(rows[1].v_strike_m_per_s < 0.8 * rows[5].v_strike_m_per_s);
    vc_action_params g;
    vc_action_params_default(&g);
    assert_int_equal(vc_action_pzm_regulation(&g, 0.4, sh, 1, rows, NULL), VC_ERR_INPUT);
}

/* The grand, forte pressed touch (0.6 m/s at the key bed), against seed 001 4.1.5
 * (times from the impact; differences explained in docs/profiles.md):
 *   repetition lever leaves the roller before the jack does (seed: first to lose it)
 *   free flight from  seed -0.5 ms; here -0.9: allowed -1.5 to -0.2
 *   string contact    seed ~1.5 ms; here 1.5:  allowed 1.0 to 2.0
 *   repetition lever  seed +2 ms;   here +2.4: allowed +1 to +3.5
 *   catch             seed ~+8 ms;  here +7.6: allowed +6 to +10
 * and for let-off 0, 1.8 and 3.8 mm (seed 001 4.1.6 after Askenfelt and Jansson):
 * free flight before the impact grows with the let-off distance; the jack meets the
 * dolly earlier the lower the dolly is set. */
static void test_grand_forte_timing(void **state)
{
    (void)state;
    const double letoff[3] = {1e-7, 1.8e-3, 3.8e-3};
    double flight[3], dolly[3];
    for (int k = 0; k < 3; k++) {
        vc_action_params p;
        vc_action_params_default(&p);
        p.letoff_m = letoff[k];
        vc_action_result *r = gen(&p, VC_TOUCH_PRESSED, 0.6);
        double t0 = r->ev.t_impact;
        assert_true(t0 > 0.0);
        const vc_action_interval *jack = NULL, *rep = NULL, *str = NULL, *rep2 = NULL, *cat = NULL,
                                 *dol = NULL;
        for (int i = 0; i < r->contacts.n; i++) {
            const vc_action_interval *iv = &r->contacts.iv[i];
            const char *nm = r->contacts.names[iv->contact];
            if (!strcmp(nm, "jack-roller") && iv->t_on_s < t0 && !jack)
                jack = iv;
            else if (!strcmp(nm, "repetition-roller") && iv->t_on_s < t0 && !rep)
                rep = iv;
            else if (!strcmp(nm, "repetition-roller") && iv->t_on_s > t0 && !rep2)
                rep2 = iv;
            else if (!strcmp(nm, "hammer-string") && !str)
                str = iv;
            else if (!strcmp(nm, "hammer-catch") && !cat)
                cat = iv;
            else if (!strcmp(nm, "jack-dolly") && !dol)
                dol = iv;
        }
        assert_non_null(jack);
        assert_non_null(rep);
        assert_non_null(str);
        assert_non_null(rep2);
        assert_non_null(cat);
        assert_non_null(dol);
        flight[k] = str->t_on_s - jack->t_off_s;
        dolly[k] = 1e3 * (dol->t_on_s - t0);
        print_message("# let-off %.1f mm: dolly %.2f, rep off %.2f, jack off %.2f, string %.2f-%.2f, "
                      "rep %.2f, catch %.2f ms\n",
                      1e3 * letoff[k], dolly[k], 1e3 * (rep->t_off_s - t0),
                      1e3 * (jack->t_off_s - t0), 1e3 * (str->t_on_s - t0),
                      1e3 * (str->t_off_s - t0), 1e3 * (rep2->t_on_s - t0),
                      1e3 * (cat->t_on_s - t0));
        if (k == 1) {
            double j = 1e3 * (jack->t_off_s - t0), d = 1e3 * (str->t_off_s - str->t_on_s);
            assert_true(rep->t_off_s < jack->t_off_s);
            assert_true(j > -1.5 && j < -0.2);
            assert_true(d > 1.0 && d < 2.0);
            assert_true(1e3 * (rep2->t_on_s - t0) > 1.0 && 1e3 * (rep2->t_on_s - t0) < 3.5);
            assert_true(1e3 * (cat->t_on_s - t0) > 6.0 && 1e3 * (cat->t_on_s - t0) < 10.0);
        }
        vc_action_result_free(&r);
    }
    assert_true(flight[0] < flight[1] && flight[1] < flight[2]);
    assert_true(dolly[2] < dolly[1] && dolly[1] < dolly[0]);
}

/* The events CSV: one row per interval plus the events, times relative to the impact. */
static void test_events_csv(void **state)
{
    (void)state;
    vc_action_params p;
    load_stein(&p);
    vc_action_result *r = gen(&p, VC_TOUCH_MASS, 0.6);
    char path[] = "/tmp/vc_pzm_ev_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(vc_action_events_write(r, path, NULL), VC_OK);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[256];
    int rows = 0, impact = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || !strncmp(line, "contact,", 8))
            continue;
        rows++;
        if (!strncmp(line, "event:impact,", 13)) {
            double t, ms;
            assert_int_equal(sscanf(line + 13, "%lf,,%lf", &t, &ms), 2);
            assert_true(fabs(t - r->ev.t_impact) < 1e-6);
            assert_true(fabs(ms) < 1e-9);
            impact = 1;
        }
    }
    fclose(f);
    unlink(path);
    assert_true(impact);
    assert_int_equal(rows, r->contacts.n + 4);
    vc_action_result_free(&r);
}

/* The shipped PZM profiles (data/profiles/stein-*.csv, named by
 * data/designs/viennese_key.ini) are what the generator makes now: kinematics to
 * 1e-12 m (closed forms for soft; the falling-mass key is integrated, 1e-9 m),
 * figures within 2 % (integral of F_act^2, RMS) and 3 % (peak), as the grand's. */
static void test_shipped_profiles(void **state)
{
    (void)state;
    vc_action_params p;
    load_stein(&p);
    const char *files[2] = {"data/profiles/stein-soft.csv", "data/profiles/stein-mass.csv"};
    for (int k = 0; k < 2; k++) {
        vc_profile *f = NULL;
        assert_int_equal(vc_profile_load(files[k], NULL, &f, NULL), VC_OK);
        vc_action_result *r = NULL;
        if (k == 0) {
            assert_int_equal(vc_profile_generate(VC_PROFILE_SOFT, &p, NULL, &r, NULL), VC_OK);
        } else {
            r = gen(&p, VC_TOUCH_MASS, 0.6);
        }
        vc_test_profile_matches(files[k], f, r->profile, k == 0 ? 1e-12 : 1e-9);
        vc_profile_free(&f);
        vc_action_result_free(&r);
    }
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ini_matches_defaults),
        cmocka_unit_test(test_kind_rejects),
        cmocka_unit_test(test_energy_conservation),
        cmocka_unit_test(test_power_balance_driven),
        cmocka_unit_test(test_mass_key_energy),
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_grand_mass),
        cmocka_unit_test(test_mass_events),
        cmocka_unit_test(test_regulation_slope),
        cmocka_unit_test(test_grand_forte_timing),
        cmocka_unit_test(test_events_csv),
        cmocka_unit_test(test_shipped_profiles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
