/* test_optim.c - the presizing problem: exact gradients vs finite differences, a
 * closed-form optimum, agreement of Ipopt and NLopt, infeasible limits, wires. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <nlopt.h>

#include "core/consts.h"
#include "optim/optim.h"
#include "optim/optim_int.h"
#include "testutil.h"

static vc_actuator_params params(double width)
{
    vc_actuator_params p;
    memset(&p, 0, sizeof p);
    p.width_m = width;
    p.clearance_m = 0.001;
    p.length_m = 0.1;
    p.window_m = 0.003;
    p.fill_factor = 0.5;
    p.wire_d_m = 0.33e-3;
    p.br_T = 1.3;
    p.mu_rec = 1.05;
    p.flux_factor = 1;
    p.rho20_ohm_m = 1.7241e-8;
    p.alpha_per_K = 0.00393;
    p.temperature_K = 293.15;
    p.density_kg_per_m3 = 8890;
    p.j_design_A_per_m2 = 5e6;
    return p;
}

static vc_sizing_limits limits(void)
{
    vc_sizing_limits l;
    memset(&l, 0, sizeof l);
    l.h_b_lo = 2e-3;
    l.h_b_hi = 60e-3;
    l.l_b_lo = 0.3e-3;
    l.l_b_hi = 10e-3;
    l.mass_max_kg = 0.075;
    l.magnet_min_m = 1e-3;
    l.g_m_per_s2 = VC_G0;
    l.objective = VC_OBJ_SUM;
    return l;
}

/* A key stroke with two force bursts: x a smooth 6 mm dip, F a background plus
 * Gaussian peaks, a and v the exact derivatives of x. */
enum { NS = 3001 };
typedef struct {
    double t[NS], x[NS], v[NS], a[NS], F[NS];
} synth;

static void make_profile(synth *p, double T, double F_peak, double phase)
{
    for (int i = 0; i < NS; i++) {
        double t = T * i / (NS - 1), w = 2 * VC_PI / T;
        p->t[i] = t;
        p->x[i] = 3e-3 * (1 - cos(w * t));
        p->v[i] = 3e-3 * w * sin(w * t);
        p->a[i] = 3e-3 * w * w * cos(w * t);
        double u = (t - (0.3 + phase) * T) / (0.02 * T), u2 = (t - 0.7 * T) / (0.03 * T);
        p->F[i] = 2 + F_peak * exp(-u * u) + 0.5 * F_peak * exp(-u2 * u2);
    }
}

static vc_sizing_profile as_profile(const synth *p, const char *name, double w)
{
    vc_sizing_profile sp = {name, NS, p->t, p->F, p->a, p->v, w};
    return sp;
}

/* One synthetic profile on the 14 mm actuator under the default limits: a test
 * adjusts p and l, then sizes with new_sizing. Static storage: the sizing borrows
 * the profile's arrays. */
typedef struct {
    synth a;
    vc_sizing_profile sp;
    vc_actuator_params p;
    vc_sizing_limits l;
} one_profile;

static void one_profile_init(one_profile *u, double T, double F_peak, double phase)
{
    make_profile(&u->a, T, F_peak, phase);
    u->sp = as_profile(&u->a, "a", 1);
    u->p = params(0.014);
    u->l = limits();
}

static vc_sizing *new_sizing(const one_profile *u)
{
    vc_sizing *s = NULL;
    vc_error err;
    assert_int_equal(vc_sizing_new(&u->p, &u->sp, 1, &u->l, &s, &err), VC_OK);
    return s;
}

/* Central differences of the scaled objective and every constraint; step 1e-6 mm
 * in mm-scaled variables: agreement to 1e-6 relative (smooth branches; the peak
 * constraints are differentiable away from a change of arg max, which a random
 * interior point does not hit). */
static void check_gradients(vc_sizing *s, const double *z)
{
    int nv = vc_sizing_n_vars(s), nc = vc_sizing_n_cons(s);
    double f, g[3], c[64], J[64 * 3];
    vc_error err;
    assert_int_equal(vc_sizing_eval(s, z, &f, g, c, J, &err), VC_OK);
    for (int j = 0; j < nv; j++) {
        double zp[3], zm[3], fp, fm, cp[64], cm[64];
        memcpy(zp, z, sizeof zp);
        memcpy(zm, z, sizeof zm);
        double h = 1e-6 * fmax(1, fabs(z[j]));
        zp[j] += h;
        zm[j] -= h;
        assert_int_equal(vc_sizing_eval(s, zp, &fp, NULL, cp, NULL, &err), VC_OK);
        assert_int_equal(vc_sizing_eval(s, zm, &fm, NULL, cm, NULL, &err), VC_OK);
        double fd = (fp - fm) / (2 * h);
        if (fabs(fd - g[j]) > 1e-6 * (fabs(g[j]) + fabs(f)))
            fail_msg("d f / d z%d: exact %.10g, fd %.10g", j, g[j], fd);
        for (int i = 0; i < nc; i++) {
            double fdc = (cp[i] - cm[i]) / (2 * h);
            if (fabs(fdc - J[i * nv + j]) > 1e-6 * (fabs(J[i * nv + j]) + fabs(c[i]) + 1e-3))
                fail_msg("d %s / d z%d: exact %.10g, fd %.10g", vc_sizing_con_name(s, i), j,
                         J[i * nv + j], fdc);
        }
    }
}

static void test_gradients(void **state)
{
    (void)state;
    static synth a, b;
    make_profile(&a, 0.2, 30, 0);
    make_profile(&b, 0.5, 50, 0.1);
    vc_sizing_profile sp[2] = {as_profile(&a, "a", 1), as_profile(&b, "b", 2)};
    vc_actuator_params p = params(0.014);
    vc_sizing_limits l = limits();
    l.j_peak_max_A_per_m2 = 8e6;
    l.j_rms_max_A_per_m2 = 3e6;
    l.V_peak_max_V = 15;
    l.I_peak_max_A = 2;
    for (int obj = 0; obj < 3; obj++) {
        l.objective = (vc_objective_kind)obj;
        vc_sizing *s = NULL;
        vc_error err;
        assert_int_equal(vc_sizing_new(&p, sp, 2, &l, &s, &err), VC_OK);
        assert_int_equal(vc_sizing_n_cons(s), 2 + 4 * 2 + (obj == VC_OBJ_MAX ? 2 : 0));
        double z[3] = {17.3, 2.7, 0.9};
        check_gradients(s, z);
        z[0] = 31.0;
        z[1] = 1.4;
        check_gradients(s, z);
        vc_sizing_free(&s);
    }
    p.magnet_thickness_m = 3e-3; /* fixed magnet: the width row changes form */
    l.objective = VC_OBJ_SUM;
    vc_sizing *s = NULL;
    vc_error err;
    assert_int_equal(vc_sizing_new(&p, sp, 2, &l, &s, &err), VC_OK);
    double z[3] = {22.0, 2.2, 0};
    check_gradients(s, z);
    vc_sizing_free(&s);
}

/* Closed form. Constant force F0 for T seconds, no motion and g = 0, so
 * F_act = F0 and E_j = R/Kf^2 F0^2 T. With continuous turns N = fill h l / A_w:
 *   R/Kf^2 = rho l_turn / (A_w N (2 L B)^2) = rho l_turn / (fill h l (2 L B)^2),
 *   l_turn = 2 (L + win + h),
 * which falls as h grows at fixed l (l_turn / h decreases), so with l pinned by
 * its bounds the optimum is where the mass constraint binds:
 *   m = dens N A_w l_turn = 2 dens fill l h (L + win + h) = m_max
 *   => h* = (-(L + win) + sqrt((L + win)^2 + 2 m_max / (dens fill l))) / 2.
 * For l = 2 mm, L = 100 mm, win = 3 mm, dens 8890, fill 0.5, m_max = 40 g:
 *   2 m_max / (dens fill l) = 0.08 / 8.89 = 8.998875e-3 m^2; (L + win)^2 = 0.010609
 *   h* = (-0.103 + sqrt(0.019607875)) / 2 = (-0.103 + 0.1400281) / 2 = 18.51405 mm.
 * B = 1.3 / (1 + 1.05 * 4 / 10) = 0.9154930 T (e = 4 mm, D = 5 mm),
 *   E* = 1.7241e-8 * 2 (0.103 + h*) F0^2 T / (0.5 * h* * 0.002 * (0.2 B)^2). */
static void test_closed_form(void **state)
{
    (void)state;
    enum { N = 11 };
    double t[N], F[N], zero[N];
    const double F0 = 20, T = 0.2;
    for (int i = 0; i < N; i++) {
        t[i] = T * i / (N - 1);
        F[i] = F0;
        zero[i] = 0;
    }
    vc_sizing_profile sp = {"constant", N, t, F, zero, zero, 1};
    vc_actuator_params p = params(0.014);
    vc_sizing_limits l = limits();
    l.g_m_per_s2 = 0;
    l.mass_max_kg = 0.040;
    l.l_b_lo = 2.0e-3;
    l.l_b_hi = 2.0e-3 * (1 + 1e-9);
    vc_sizing *s = NULL;
    vc_error err;
    assert_int_equal(vc_sizing_new(&p, &sp, 1, &l, &s, &err), VC_OK);
    const double h_star = 18.51405e-3;
    double B = 1.3 / (1 + 1.05 * 4.0 / 10.0);
    double E_star = 1.7241e-8 * 2 * (0.103 + h_star) * F0 * F0 * T /
                    (0.5 * h_star * 0.002 * (0.2 * B) * (0.2 * B));
    for (int k = 0; k < 2; k++) {
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        double z0[3];
        vc_sizing_start(s, 0.010, 0.002, z0);
        vc_solve_result r;
        assert_int_equal(vc_sizing_solve(s, (vc_solver_kind)k, &o, z0, &r, &err), VC_OK);
        if (!r.converged)
            fail_msg("%s did not converge: %s", vc_solver_kind_str((vc_solver_kind)k), r.status_msg);
        if (vc_test_reldiff(r.z[0] * 1e-3, h_star) > 2e-6)
            fail_msg("%s: h_b = %.9g mm, closed form %.9g mm", vc_solver_kind_str((vc_solver_kind)k),
                     r.z[0], h_star * 1e3);
        vc_sizing_point pt;
        assert_int_equal(vc_sizing_point_eval(s, r.z[0] * 1e-3, r.z[1] * 1e-3, &pt, &err), VC_OK);
        if (vc_test_reldiff(pt.E_total_J, E_star) > 1e-5)
            fail_msg("E_j = %.9g J, closed form %.9g J", pt.E_total_J, E_star);
        assert_true(vc_test_reldiff(pt.act.mass_kg, 0.040) < 1e-7);
        /* the mass constraint is active with a positive multiplier */
        assert_true(r.lambda[1] > 0);
        assert_true(r.kkt_residual < 1e-5);
        vc_solve_result_clear(&r);
    }
    vc_sizing_free(&s);
}

/* Ipopt and NLopt (global + local) land on the same optimum, for three key widths
 * and the sum and max objectives: E_j within 1e-4 relative. */
static void test_solvers_agree(void **state)
{
    (void)state;
    static synth a, b;
    make_profile(&a, 0.2, 30, 0);
    make_profile(&b, 0.5, 50, 0.1);
    vc_sizing_profile sp[2] = {as_profile(&a, "soft-like", 1), as_profile(&b, "blow-like", 1)};
    const double widths[3] = {0.014, 0.012, 0.018};
    for (int wi = 0; wi < 3; wi++) {
        for (int obj = 0; obj < 2; obj++) {
            vc_actuator_params p = params(widths[wi]);
            vc_sizing_limits l = limits();
            l.objective = (vc_objective_kind)obj;
            vc_sizing *s = NULL;
            vc_error err;
            assert_int_equal(vc_sizing_new(&p, sp, 2, &l, &s, &err), VC_OK);
            double z0[3], E[2];
            vc_sizing_start(s, 0.0198, 0.0021, z0);
            for (int k = 0; k < 2; k++) {
                vc_solve_opts o;
                vc_solve_opts_default(&o);
                vc_solve_result r;
                assert_int_equal(vc_sizing_solve(s, (vc_solver_kind)k, &o, z0, &r, &err), VC_OK);
                if (!r.converged)
                    fail_msg("w %g obj %d %s: %s", widths[wi], obj,
                             vc_solver_kind_str((vc_solver_kind)k), r.status_msg);
                vc_sizing_point pt;
                assert_int_equal(vc_sizing_point_eval(s, r.z[0] * 1e-3, r.z[1] * 1e-3, &pt, &err), VC_OK);
                E[k] = pt.E_total_J;
                assert_true(r.kkt_residual < 1e-4);
                if (k == 1)
                    assert_true(r.global_evaluations > 0);
                vc_solve_result_clear(&r);
            }
            if (vc_test_reldiff(E[0], E[1]) > 1e-4)
                fail_msg("width %g mm obj %d: Ipopt %.10g J, NLopt %.10g J", widths[wi] * 1e3, obj,
                         E[0], E[1]);
            vc_sizing_free(&s);
        }
    }
}

/* A peak current-density limit below what any feasible coil can reach. */
static void test_infeasible(void **state)
{
    (void)state;
    static one_profile u;
    one_profile_init(&u, 0.2, 30, 0);
    u.l.j_peak_max_A_per_m2 = 0.05e6;
    vc_sizing *s = new_sizing(&u);
    vc_error err;
    for (int k = 0; k < 2; k++) {
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        double z0[3];
        vc_sizing_start(s, 0.0198, 0.0021, z0);
        vc_solve_result r;
        vc_sizing_solve(s, (vc_solver_kind)k, &o, z0, &r, &err);
        assert_false(r.converged);
        assert_int_equal(r.outcome, VC_SOLVE_INFEASIBLE);
        assert_true(r.max_violation > 0.1);
        int jp = -1;
        for (int i = 0; i < vc_sizing_n_cons(s); i++)
            if (strncmp(vc_sizing_con_name(s, i), "j_peak", 6) == 0)
                jp = i;
        assert_true(jp >= 0 && r.c[jp] > 0.1);
        vc_solve_result_clear(&r);
    }
    vc_sizing_free(&s);
}

/* Wire figures follow the circuit equations: at N turns R scales with N, Kf with
 * N, and the peak current with 1/N; the choice has a non-negative margin. */
static void test_wire(void **state)
{
    (void)state;
    static one_profile u;
    one_profile_init(&u, 0.5, 40, 0);
    vc_sizing *s = new_sizing(&u);
    vc_error err;
    vc_wire_choice w1, w2;
    assert_int_equal(vc_wire_eval(s, 0.0198, 0.0021, 0.33e-3, 0.368e-3, 100, 15, 2, 0, &w1, &err), VC_OK);
    assert_int_equal(vc_wire_eval(s, 0.0198, 0.0021, 0.33e-3, 0.368e-3, 200, 15, 2, 0, &w2, &err), VC_OK);
    assert_true(vc_test_reldiff(w2.R_ohm, 2 * w1.R_ohm) < 1e-12);
    assert_true(vc_test_reldiff(w2.Kf_N_per_A, 2 * w1.Kf_N_per_A) < 1e-12);
    assert_true(vc_test_reldiff(w2.L_H, 4 * w1.L_H) < 1e-12);
    /* current: F_act / Kf with the mass of each coil */
    assert_true(w2.I_peak_A < w1.I_peak_A && w2.I_peak_A > 0.45 * w1.I_peak_A);
    vc_wire_table t;
    assert_int_equal(vc_wire_table_load("data/wires/iec60317_grade1.csv", &t, &err), VC_OK);
    assert_true(t.n > 10);
    vc_wire_choice best;
    assert_int_equal(vc_wire_choose(s, 0.0198, 0.0021, &t, 15, 2, 0.85, &best, &err), VC_OK);
    assert_true(best.margin >= 0);
    assert_true(best.V_peak_V <= 15 && best.I_peak_A <= 2);
    /* the winding fills at least 85 % of the turns the fill factor allows */
    int Nfull = (int)floor(0.5 * 0.0198 * 0.0021 / (VC_PI * best.d_m * best.d_m / 4) + 1e-9);
    assert_true(best.N >= 0.85 * Nfull && best.N <= Nfull);
    /* no (wire, N) of the table within that range beats it */
    for (int w = 0; w < t.n; w++) {
        int Nmax = (int)floor(0.5 * 0.0198 * 0.0021 / (VC_PI * t.w[w].d_m * t.w[w].d_m / 4) + 1e-9);
        for (int N = (int)ceil(0.85 * Nmax - 1e-9); N <= Nmax; N++) {
            vc_wire_choice c;
            assert_int_equal(vc_wire_eval(s, 0.0198, 0.0021, t.w[w].d_m, t.w[w].d_overall_m, N, 15, 2, 0, &c, &err), VC_OK);
            assert_true(c.margin <= best.margin + 1e-12);
        }
    }
    vc_wire_table_clear(&t);
    vc_sizing_free(&s);
}

/* The voltage's L di/dt is taken over one control period: a force step of dF in
 * one sample gives di/dt = dF / (Kf window) at the step, so with no motion and no
 * gravity V_peak = R dF / Kf + L dF / (Kf window) exactly (the step sample sees
 * both the full current and the secant over the window). */
static void test_rate_window(void **state)
{
    (void)state;
    enum { N = 2001 };
    static double t[N], F[N], zero[N];
    for (int i = 0; i < N; i++) {
        t[i] = i * 1e-4;
        F[i] = i >= 1000 ? 10.0 : 0.0;
        zero[i] = 0;
    }
    vc_sizing_profile sp = {"step", N, t, F, zero, zero, 1};
    vc_actuator_params p = params(0.014);
    vc_sizing_limits l = limits();
    l.g_m_per_s2 = 0;
    for (int k = 0; k < 2; k++) {
        l.rate_window_s = k ? 1e-3 : 0;
        vc_sizing *s = NULL;
        vc_error err;
        assert_int_equal(vc_sizing_new(&p, &sp, 1, &l, &s, &err), VC_OK);
        vc_wire_choice w;
        assert_int_equal(vc_wire_eval(s, 0.0198, 0.0021, 0.33e-3, 0.368e-3, 218, 15, 2, 0, &w, &err), VC_OK);
        double win = k ? 1e-3 : 2e-4; /* no window: the two neighbouring samples */
        double expect = w.R_ohm * 10 / w.Kf_N_per_A + w.L_H * 10 / (w.Kf_N_per_A * win);
        if (vc_test_reldiff(w.V_peak_V, expect) > 1e-9)
            fail_msg("window %g s: V_peak %.10g, expected %.10g", win, w.V_peak_V, expect);
        vc_sizing_free(&s);
    }
}

/* The back-EMF brakes: a coil pushing up (F > 0) on a key going down (v > 0) sees
 * V = R F / Kf - Kf v (eq. 4 with the velocity along the force, -v), smaller than
 * the resistive drop alone; the wrong sign would give R F / Kf + Kf v. */
static void test_back_emf_brakes(void **state)
{
    (void)state;
    enum { N = 501 };
    static double t[N], F[N], v[N], zero[N];
    for (int i = 0; i < N; i++) {
        t[i] = i * 1e-4;
        F[i] = 10.0;
        v[i] = 0.1;
        zero[i] = 0;
    }
    vc_sizing_profile sp = {"press", N, t, F, zero, v, 1};
    vc_actuator_params p = params(0.014);
    vc_sizing_limits l = limits();
    l.g_m_per_s2 = 0;
    vc_sizing *s = NULL;
    vc_error err;
    assert_int_equal(vc_sizing_new(&p, &sp, 1, &l, &s, &err), VC_OK);
    vc_wire_choice w;
    assert_int_equal(vc_wire_eval(s, 0.0198, 0.0021, 0.33e-3, 0.368e-3, 218, 15, 2, 0, &w, &err), VC_OK);
    double expect = fabs(w.R_ohm * 10 / w.Kf_N_per_A - w.Kf_N_per_A * 0.1);
    if (vc_test_reldiff(w.V_peak_V, expect) > 1e-12)
        fail_msg("V_peak %.10g, expected %.10g (R i %.4g, Kf v %.4g)", w.V_peak_V, expect,
                 w.R_ohm * 10 / w.Kf_N_per_A, w.Kf_N_per_A * 0.1);
    vc_sizing_free(&s);
}

/* A Kf correction c: constant c0 scales Kf by c0, so E_j = R/Kf^2 Q by 1/c0^2
 * exactly; with a gradient the exact derivatives still match central
 * differences (every constraint, the underhang and magnet-mass rows included). */
static void test_kf_correction(void **state)
{
    (void)state;
    static synth a, b;
    make_profile(&a, 0.2, 30, 0);
    make_profile(&b, 0.5, 50, 0.1);
    vc_sizing_profile sp[2] = {as_profile(&a, "a", 1), as_profile(&b, "b", 1)};
    vc_actuator_params p = params(0.014);
    p.magnet_height_m = 0.030;
    p.magnet_gap_m = 0.003;
    p.magnet_density_kg_per_m3 = 7500;
    p.support_density_kg_per_m3 = 600;
    vc_sizing_limits l = limits();
    l.underhung = 1;
    l.stroke_m = 0.005;
    l.overhang_m = 0.001;
    l.magnet_mass_max_kg = 0.3;
    l.j_peak_max_A_per_m2 = 8e6;
    l.V_peak_max_V = 15;
    l.I_peak_max_A = 2;
    vc_sizing *s = NULL;
    vc_error err;
    assert_int_equal(vc_sizing_new(&p, sp, 2, &l, &s, &err), VC_OK);
    assert_true(vc_sizing_stroke(s) == 0.005);
    vc_sizing_point p0, p1;
    assert_int_equal(vc_sizing_point_eval(s, 0.015, 0.003, &p0, &err), VC_OK);
    vc_kf_correction k = {0.8, 0, 0, 0.015, 0.003, 0, 0, 0};
    vc_sizing_set_kf_correction(s, &k);
    assert_int_equal(vc_sizing_point_eval(s, 0.015, 0.003, &p1, &err), VC_OK);
    for (int q = 0; q < 2; q++)
        assert_true(vc_test_reldiff(p1.E_j_J[q], p0.E_j_J[q] / 0.64) < 1e-13);
    assert_true(vc_test_reldiff(p1.act.Kf_N_per_A, 0.8 * p0.act.Kf_N_per_A) < 1e-14);
    assert_true(vc_test_reldiff(p1.j_peak_A_per_m2[1], p0.j_peak_A_per_m2[1] / 0.8) < 1e-12);
    k = (vc_kf_correction){0.9, -4.0, 25.0, 0.016, 0.0025, 0, 0, 0};
    vc_sizing_set_kf_correction(s, &k);
    double z[3] = {14.0, 3.1, 0};
    check_gradients(s, z);
    z[0] = 17.5;
    z[1] = 2.2;
    check_gradients(s, z);
    /* at the expansion point the value is c0 */
    assert_int_equal(vc_sizing_point_eval(s, 0.016, 0.0025, &p1, &err), VC_OK);
    vc_sizing_set_kf_correction(s, NULL);
    assert_int_equal(vc_sizing_point_eval(s, 0.016, 0.0025, &p0, &err), VC_OK);
    assert_true(vc_test_reldiff(p1.act.Kf_N_per_A, 0.9 * p0.act.Kf_N_per_A) < 1e-14);
    vc_sizing_free(&s);
}

static int con_index(const vc_sizing *s, const char *name)
{
    for (int i = 0; i < vc_sizing_n_cons(s); i++)
        if (strcmp(vc_sizing_con_name(s, i), name) == 0)
            return i;
    return -1;
}

/* Solve with both solvers; E_j must agree to 1e-6 relative. */
static void solve_both(vc_sizing *s, vc_solve_result r[2])
{
    vc_error err;
    double z0[3];
    vc_sizing_start(s, 0.0198, 0.0021, z0);
    double E[2];
    for (int k = 0; k < 2; k++) {
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        assert_int_equal(vc_sizing_solve(s, (vc_solver_kind)k, &o, z0, &r[k], &err), VC_OK);
        if (!r[k].converged)
            fail_msg("%s: %s", vc_solver_kind_str((vc_solver_kind)k), r[k].status_msg);
        assert_true(r[k].kkt_residual < 1e-5);
        vc_sizing_point pt;
        assert_int_equal(vc_sizing_point_eval(s, r[k].z[0] * 1e-3, r[k].z[1] * 1e-3, &pt, &err), VC_OK);
        E[k] = pt.E_total_J;
    }
    if (vc_test_reldiff(E[0], E[1]) > 1e-6)
        fail_msg("Ipopt %.10g J, NLopt %.10g J", E[0], E[1]);
}

/* The underhung coil. Fixed 20 mm magnets, 5 mm stroke, 1 mm overhang: the coil
 * may be at most 20 - 2 (5 + 1) = 8 mm tall, and the copper-limited optimum
 * (about 30 mm, test_solvers_agree) is pushed onto that row. Magnets that follow
 * the coil (auto) with a 0.3 kg limit: 4 D (h_b + 12 mm) l 7500 kg/m3 = 0.3 kg at
 * the optimum. Both solvers, exact gradients. */
static void test_underhung_sizing(void **state)
{
    (void)state;
    static one_profile u;
    one_profile_init(&u, 0.5, 50, 0.1);
    u.p.magnet_height_m = 0.020;
    u.p.magnet_gap_m = 0.003;
    u.p.magnet_density_kg_per_m3 = 7500;
    u.l.underhung = 1;
    u.l.stroke_m = 0.005;
    u.l.overhang_m = 0.001;
    vc_sizing *s = new_sizing(&u);
    vc_error err;
    int iu = con_index(s, "underhang");
    assert_true(iu >= 0 && con_index(s, "magnet_mass") < 0);
    vc_solve_result r[2];
    solve_both(s, r);
    for (int k = 0; k < 2; k++) {
        if (fabs(r[k].z[0] - 8.0) > 1e-6)
            fail_msg("%s: h_b %.9g mm, the underhang allows 8 mm", vc_solver_kind_str((vc_solver_kind)k),
                     r[k].z[0]);
        assert_true(r[k].lambda[iu] > 0);
        vc_sizing_point pt;
        assert_int_equal(vc_sizing_point_eval(s, r[k].z[0] * 1e-3, r[k].z[1] * 1e-3, &pt, &err), VC_OK);
        assert_true(fabs(pt.act.window_m - (0.003 + 0.020 - 0.008)) < 1e-9); /* centred */
        vc_solve_result_clear(&r[k]);
    }
    vc_sizing_free(&s);

    /* without a stroke from the caller it comes from the velocities: the
     * profile's x = 3 mm (1 - cos) peaks at 6 mm, and int v dt recovers it
     * (trapezoidal error (T/n)^2 x''/12 ~ 1e-8 relative at 3001 samples) */
    u.l.stroke_m = 0;
    s = new_sizing(&u);
    if (vc_test_reldiff(vc_sizing_stroke(s), 6e-3) > 1e-6)
        fail_msg("stroke from the velocities %.9g mm, x peaks at 6 mm", vc_sizing_stroke(s) * 1e3);
    vc_sizing_free(&s);
    u.l.stroke_m = 0.005;

    u.p.magnet_height_m = 0; /* auto */
    u.l.magnet_mass_max_kg = 0.3;
    s = new_sizing(&u);
    int im = con_index(s, "magnet_mass");
    assert_true(im >= 0 && con_index(s, "underhang") < 0);
    solve_both(s, r);
    for (int k = 0; k < 2; k++) {
        double hb = r[k].z[0] * 1e-3, lb = r[k].z[1] * 1e-3, D = (0.014 - lb - 0.002) / 2;
        double mm = 4 * D * (hb + 0.012) * 0.1 * 7500;
        if (fabs(mm - 0.3) > 1e-7)
            fail_msg("%s: magnets %.9g kg at h_b %.6g mm, l_b %.6g mm; limit 0.3 kg",
                     vc_solver_kind_str((vc_solver_kind)k), mm, hb * 1e3, lb * 1e3);
        assert_true(r[k].lambda[im] > 0);
        vc_solve_result_clear(&r[k]);
    }
    vc_sizing_free(&s);
}

/* A box (a trust region) restricts the variables and clearing it restores the
 * bounds: from inside the box, the optimum is on its upper h_b edge. */
static void test_trust_box(void **state)
{
    (void)state;
    static one_profile u;
    one_profile_init(&u, 0.5, 50, 0.1);
    vc_sizing *s = new_sizing(&u);
    double lo0[3], hi0[3], lo[3] = {10, 2.0, 0}, hi[3] = {12, 2.5, 0}, blo[3], bhi[3];
    vc_sizing_bounds(s, lo0, hi0);
    vc_sizing_set_box(s, lo, hi);
    vc_sizing_bounds(s, blo, bhi);
    assert_true(blo[0] == 10 && bhi[0] == 12 && blo[1] == 2.0 && bhi[1] == 2.5);
    vc_solve_result r[2];
    solve_both(s, r);
    for (int k = 0; k < 2; k++) {
        assert_true(fabs(r[k].z[0] - 12) < 1e-6);
        assert_true(r[k].z[1] >= 2.0 - 1e-9 && r[k].z[1] <= 2.5 + 1e-9);
        vc_solve_result_clear(&r[k]);
    }
    vc_sizing_set_box(s, NULL, NULL);
    vc_sizing_bounds(s, blo, bhi);
    assert_true(memcmp(blo, lo0, 2 * sizeof *lo0) == 0 && memcmp(bhi, hi0, 2 * sizeof *hi0) == 0);
    vc_sizing_free(&s);
}

/* A solver stopped by optim.max_eval has not converged, whichever solver: both end
 * with the cap as their outcome (NLopt's MAXEVAL_REACHED used to pass as success),
 * at a feasible point with a KKT residual that says how far it is from the optimum.
 * The default cap converges on the same problem (test_solvers_agree). */
static void test_eval_cap(void **state)
{
    (void)state;
    static synth a;
    make_profile(&a, 0.2, 30, 0);
    vc_sizing_profile sp = as_profile(&a, "a", 1);
    vc_actuator_params p = params(0.014);
    vc_sizing_limits l = limits();
    vc_sizing *s = NULL;
    vc_error err;
    assert_int_equal(vc_sizing_new(&p, &sp, 1, &l, &s, &err), VC_OK);
    for (int k = 0; k < 2; k++) {
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        o.max_eval = 4;
        double z0[3];
        vc_sizing_start(s, 0.0198, 0.0021, z0);
        vc_solve_result r;
        assert_int_equal(vc_sizing_solve(s, (vc_solver_kind)k, &o, z0, &r, &err), VC_OK);
        if (r.outcome != VC_SOLVE_CAP || r.converged)
            fail_msg("%s at 4 evaluations: %s (%s)", vc_solver_kind_str((vc_solver_kind)k),
                     vc_solve_outcome_str(r.outcome), r.status_msg);
        assert_true(isfinite(r.kkt_residual) && r.kkt_residual > VC_SOLVE_KKT_ACCEPT);
        vc_solve_result_clear(&r);
    }
    vc_sizing_free(&s);
}

/* Every nlopt_result has its outcome or error (the table in solver_nlopt.c). */
static void test_nlopt_codes(void **state)
{
    (void)state;
    static const struct { int code; vc_solve_outcome o; vc_status st; } t[] = {
        {NLOPT_SUCCESS, VC_SOLVE_CONVERGED, VC_OK},
        {NLOPT_STOPVAL_REACHED, VC_SOLVE_CONVERGED, VC_OK},
        {NLOPT_FTOL_REACHED, VC_SOLVE_CONVERGED, VC_OK},
        {NLOPT_XTOL_REACHED, VC_SOLVE_CONVERGED, VC_OK},
        {NLOPT_MAXEVAL_REACHED, VC_SOLVE_CAP, VC_OK},
        {NLOPT_MAXTIME_REACHED, VC_SOLVE_CAP, VC_OK},
        {NLOPT_ROUNDOFF_LIMITED, VC_SOLVE_STALLED, VC_OK},
        {NLOPT_FAILURE, VC_SOLVE_STALLED, VC_OK},
        {NLOPT_FORCED_STOP, VC_SOLVE_STALLED, VC_ERR_NUMERIC},
        {NLOPT_OUT_OF_MEMORY, VC_SOLVE_STALLED, VC_ERR_NOMEM},
        {NLOPT_INVALID_ARGS, VC_SOLVE_STALLED, VC_ERR_INTERNAL},
        {42, VC_SOLVE_STALLED, VC_ERR_INTERNAL},
    };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        vc_status st = VC_ERR_USAGE;
        vc_solve_outcome o = vc_sz_nlopt_outcome(t[i].code, &st);
        if (st != t[i].st || (st == VC_OK && o != t[i].o))
            fail_msg("nlopt code %d: %s, status %d", t[i].code, vc_solve_outcome_str(o), (int)st);
    }
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gradients),
        cmocka_unit_test(test_closed_form),
        cmocka_unit_test(test_solvers_agree),
        cmocka_unit_test(test_infeasible),
        cmocka_unit_test(test_eval_cap),
        cmocka_unit_test(test_nlopt_codes),
        cmocka_unit_test(test_wire),
        cmocka_unit_test(test_rate_window),
        cmocka_unit_test(test_back_emf_brakes),
        cmocka_unit_test(test_kf_correction),
        cmocka_unit_test(test_underhung_sizing),
        cmocka_unit_test(test_trust_box),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
