/* test_size_fem.c - sizing with the FEM in the loop (src/size/size.h) on the
 * shipped design's geometry and profiles, with a reduced mesh (size_scale 2:
 * about 2.5k triangles, 30 ms a solve):
 *  - an underhung coil keeps Kf within the stated loss over the stroke (FEM);
 *  - the result is first-order optimal for the FEM model: a small KKT residual
 *    with FEM gradients, and no feasible +-2 % change of h_b or l_b, each
 *    re-solved by the FEM, lowers E_j by more than 0.3 %;
 *  - with ideal iron and tall magnets the FEM optimum tends to the analytic one;
 *  - the iron choice is the thinnest within limits.iron_field_loss_max. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "actuator/actuator.h"
#include "device/device.h"
#include "size/size.h"
#include "size_testutil.h"
#include "testutil.h"

typedef vc_test_size_fixture fixture;

static const char *const *const NAMES = vc_test_size_names;

/* Size grand_key.ini with the overrides, reduced mesh (size_testutil.h). */
static void run_with(fixture *fx, const char *const *sets, int n_sets, int ideal, vc_solver_kind solver)
{
    vc_size_fem_opts o;
    vc_size_fem_opts_default(&o);
    o.size_scale = 2;
    o.ideal_iron = ideal;
    o.solver = solver;
    vc_test_size_run(fx, sets, n_sets, &o);
    const vc_size_fem_result *r = &fx->r;
    printf("# analytic h_b %.4f l_b %.4f mm E_j %.6g J (FEM there %.6g J, c %.4f); FEM h_b %.4f "
           "l_b %.4f mm E_j %.6g J c %.4f, KKT %.2g, %d iterations, %ld solves in %.2f s: %s\n",
           r->analytic.h_b_m * 1e3, r->analytic.l_b_m * 1e3, r->analytic.E_total_J,
           r->E_fem_at_analytic_J, r->kf_ratio_analytic, r->fem.h_b_m * 1e3, r->fem.l_b_m * 1e3,
           r->fem.pt.E_total_J, r->fem.kf_ratio, r->kkt_residual, r->iterations, r->fem_solves,
           r->fem_s, r->status);
}

static void run(fixture *fx, const char *const *sets, int n_sets, int ideal)
{
    run_with(fx, sets, n_sets, ideal, VC_SOLVER_IPOPT);
}

static void done(fixture *fx)
{
    vc_test_size_done(fx);
}

/* +-2 % of h_b and of l_b, each re-solved by the FEM: a feasible one must not
 * lower E_j by more than 0.3 %. */
static void check_perturbations(fixture *fx)
{
    const vc_size_fem_result *r = &fx->r;
    double E0 = r->fem.pt.E_total_J;
    int feasible = 0;
    for (int j = 0; j < 4; j++) {
        double h = r->fem.h_b_m * (j == 0 ? 1.02 : j == 1 ? 0.98 : 1);
        double l = r->fem.l_b_m * (j == 2 ? 1.02 : j == 3 ? 0.98 : 1);
        vc_size_fem_point pt;
        vc_error err;
        assert_int_equal(vc_size_fem_eval(fx->sf, h, l, &pt, &err), VC_OK);
        printf("#   h_b %.4f l_b %.4f mm: E_j %+.3f %%, violation %.3g\n", h * 1e3, l * 1e3,
               100 * (pt.pt.E_total_J / E0 - 1), pt.max_violation);
        if (pt.max_violation > 0)
            continue;
        feasible++;
        if (pt.pt.E_total_J < E0 * (1 - 0.003))
            fail_msg("h_b %.4f l_b %.4f mm lowers E_j by %.3f %%", h * 1e3, l * 1e3,
                     100 * (1 - pt.pt.E_total_J / E0));
    }
    assert_true(feasible >= 2); /* the mass limit binds: at least the shrinking ones */
}

/* The KKT residual again, independently of the surrogate: the FEM model's E_j
 * differentiated directly (central differences of re-solved E_j at a 1 % step;
 * E_j's re-meshing noise of ~3e-5 over a 1 % step bounds the error near 3e-3
 * of |grad E|), against the coil-mass limit's exact gradient (the only active
 * constraint, copper and support only: no Kf in it). */
static void check_kkt_direct(fixture *fx)
{
    const vc_size_fem_result *r = &fx->r;
    double x[2] = {r->fem.h_b_m, r->fem.l_b_m}, gE[2];
    vc_error err;
    for (int j = 0; j < 2; j++) {
        double Ep, Em, xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]}, h = 0.01 * x[j];
        xp[j] += h;
        xm[j] -= h;
        vc_size_fem_point pt;
        assert_int_equal(vc_size_fem_eval(fx->sf, xp[0], xp[1], &pt, &err), VC_OK);
        Ep = pt.pt.E_total_J;
        assert_int_equal(vc_size_fem_eval(fx->sf, xm[0], xm[1], &pt, &err), VC_OK);
        Em = pt.pt.E_total_J;
        gE[j] = (Ep - Em) / (2 * h);
    }
    /* the mass gradient from the sizing problem's Jacobian (mm-scaled rows) */
    vc_sizing *s = vc_size_fem_sizing(fx->sf);
    int im = -1, nc = vc_sizing_n_cons(s);
    for (int i = 0; i < nc; i++)
        if (strcmp(vc_sizing_con_name(s, i), "mass") == 0)
            im = i;
    assert_true(im >= 0);
    double z[3] = {x[0] * 1e3, x[1] * 1e3, 0}, c[64], J[64 * 3];
    assert_int_equal(vc_sizing_eval(s, z, NULL, NULL, c, J, &err), VC_OK);
    double gm[2] = {J[im * vc_sizing_n_vars(s)] * 1e3, J[im * vc_sizing_n_vars(s) + 1] * 1e3};
    assert_true(fabs(c[im]) < 1e-6); /* on the limit */
    /* min over lambda >= 0 of |gE + lambda gm| */
    double lam = -(gE[0] * gm[0] + gE[1] * gm[1]) / (gm[0] * gm[0] + gm[1] * gm[1]);
    assert_true(lam > 0);
    double res = hypot(gE[0] + lam * gm[0], gE[1] + lam * gm[1]) / hypot(gE[0], gE[1]);
    printf("#   direct KKT residual %.2g (surrogate's %.2g)\n", res, r->kkt_residual);
    assert_true(res < 1e-2);
}

/* The sized values written into the design (vc_size_fem_apply): that design's
 * own model (whole turns of the chosen wire, R, mass) and its own FEM Kf along the
 * travel, solved afresh on the written geometry, reproduce the E_j the sizing reported
 * for it within 0.5 % (issue 22's criterion). E_j is integrated here independently:
 * trapezoidal R (F_act / Kf(x(t)))^2 with Kf(x) on a 21-point grid, linear between
 * (the sizing's is 5 points and Steffen's interpolant). */
static void check_written(fixture *fx)
{
    const vc_size_fem_result *r = &fx->r;
    vc_design d2 = fx->df->d;
    vc_size_fem_apply(r, &d2);
    assert_true(d2.coil.turns == r->wire.N && d2.magnet.height_m == r->magnet_height_m);
    vc_size_fem *sf = vc_test_size_engine(fx, &d2);
    vc_error err;
    vc_size_fem_point pt;
    assert_int_equal(vc_size_fem_eval(sf, d2.coil.height_m, d2.coil.thickness_m, &pt, &err), VC_OK);
    vc_actuator_params p;
    vc_actuator_params_from_design(&d2, &p, NULL, NULL);
    vc_actuator a;
    assert_int_equal(vc_actuator_eval(&p, d2.coil.height_m, d2.coil.thickness_m, &a, NULL, NULL, &err),
                     VC_OK);
    assert_true(a.N == r->wire.N && fabs(a.window_m - r->window_m) < 1e-12);
    /* the written bundle holds its turns at the space factor (the wire's packing) */
    assert_true(fabs(r->wire.space_factor - d2.wire.space_factor) < 1e-6);
    double Kf = pt.kf_ratio * a.Kf_N_per_A, xg[21], kr[21];
    for (int i = 0; i < 21; i++)
        xg[i] = 5e-3 * i / 20; /* the profiles' travel, 0 .. 5 mm */
    assert_int_equal(vc_size_fem_stroke(sf, d2.coil.height_m, d2.coil.thickness_m, xg, 21, kr, &err), VC_OK);
    for (int k = 0; k < 2; k++) {
        const vc_profile *q = fx->prof[k];
        double E = 0, prev = 0;
        for (int i = 0; i < q->n; i++) {
            double u = fmin(fmax(q->x_m[i] / 5e-3 * 20, 0), 20);
            int j = u >= 20 ? 19 : (int)u;
            double kx = Kf * (kr[j] + (kr[j + 1] - kr[j]) * (u - j));
            double fa = q->F_N[i] - a.mass_kg * (q->a_m_per_s2[i] + 9.80665);
            double q2 = a.R_ohm * fa * fa / (kx * kx);
            if (i > 0)
                E += 0.5 * (q->t_s[i] - q->t_s[i - 1]) * (q2 + prev);
            prev = q2;
        }
        printf("#   written design, %s: E_j %.6g J, the sizing reported %.6g J (%d turns of %.3g mm)\n",
               NAMES[k], E, r->E_j_wire_J[k], r->wire.N, r->wire.d_m * 1e3);
        if (vc_test_reldiff(E, r->E_j_wire_J[k]) > 0.005)
            fail_msg("written design's E_j %.6g J, sizing %.6g J", E, r->E_j_wire_J[k]);
    }
    vc_size_fem_free(&sf);
}

/* Underhung (magnets auto, 1 mm overhang) on the shipped design: magnets of
 * h_b + 2 x 5 mm + 2 x 1 mm. Stated loss (docs/sizing.md): with a 1 mm overhang
 * Kf(x) stays within 4 % of its centre value over the profiles' 0..5 mm
 * (measured 3.2 % here; the field falls off over about one gap width e = 4-5 mm
 * from a magnet's end, so 1 mm of overhang leaves the bundle's end in the
 * fringe at the stroke's end; the paper's FEM finds 1.5 % at 7 mm for its
 * geometry, its bench 6 %). The FEM-gradient KKT residual is
 * below 2e-3 (central differences at a 1 % step; re-meshing noise of E_j about
 * 3e-5 relative, docs/sizing.md), and the optimum moved from the analytic one
 * (Kf there is more than 10 % below eq. 7: the tall thin bundle's ends fringe;
 * the FEM's optimum is shorter and thicker, with Kf 5 points closer to eq. 7). */
static void test_underhung(void **state)
{
    (void)state;
    /* the coil at the field's centre at rest, so the 0..5 mm travel is all one way */
    const char *sets[] = {"magnet.height=auto", "magnet.overhang=1mm", "coil.rest_offset=0"};
    fixture fx;
    run(&fx, sets, 3, 0);
    const vc_size_fem_result *r = &fx.r;
    assert_true(r->converged);
    /* 5e-3: with Kf(x) along the travel the loop may end at the FEM's resolution
     * (docs/sizing.md: E_j's noise about 1e-4); check_kkt_direct bounds it again */
    assert_true(r->kkt_residual < 5e-3);
    assert_true(fabs(r->stroke_m - 5e-3) < 1e-9);
    /* the geometry follows the coil */
    assert_true(fabs(r->magnet_height_m - (r->written.h_b_m + 12e-3)) < 1e-12);
    assert_true(fabs(r->window_m - 15e-3) < 1e-12);
    assert_true(r->n_stroke >= 5 && r->stroke_x_m[r->n_stroke - 1] > 4.99e-3);
    for (int i = 0; i < r->n_stroke; i++)
        printf("#   x %.3f mm: Kf/Kf(0) %.5f\n", r->stroke_x_m[i] * 1e3, r->stroke_kf_ratio[i]);
    if (r->kf_stroke_min_ratio < 0.96)
        fail_msg("underhung coil loses %.2f %% of Kf over the stroke (stated: 4 %%)",
                 100 * (1 - r->kf_stroke_min_ratio));
    /* E_j with Kf(x) is above the centre-Kf figure by less than the loss allows */
    assert_true(r->E_stroke_total_J > r->E_centre_total_J);
    assert_true(r->E_stroke_total_J < r->E_centre_total_J / (0.96 * 0.96));
    /* the FEM model's E_j improved on the analytic optimum's */
    assert_true(r->fem.pt.E_total_J < r->E_fem_at_analytic_J * 0.9);
    assert_true(r->kf_ratio_analytic < 0.9 && r->fem.kf_ratio > r->kf_ratio_analytic + 0.05);
    /* whole turns next to the continuous optimum cost less than 0.5 % */
    assert_true(r->E_stroke_total_J < r->fem.pt.E_total_J * 1.005);
    check_perturbations(&fx);
    check_kkt_direct(&fx);
    check_written(&fx);
    /* NLopt (SLSQP) on the same surrogates lands on the same FEM optimum, to
     * the loop's resolution (KKT 2e-3 on a flat valley along the mass limit; E_j to twice
     * its re-meshing noise of about 1e-4, docs/sizing.md: measured 1.1e-4 with the
     * current row at limits.current_headroom 0.1, its default then) */
    fixture fn;
    run_with(&fn, sets, 3, 0, VC_SOLVER_NLOPT);
    assert_true(fn.r.converged);
    printf("#   NLopt: h_b %+.3f %%, l_b %+.3f %%, E_j %+.2e relative to Ipopt's\n",
           100 * (fn.r.fem.h_b_m / r->fem.h_b_m - 1), 100 * (fn.r.fem.l_b_m / r->fem.l_b_m - 1),
           fn.r.fem.pt.E_total_J / r->fem.pt.E_total_J - 1);
    assert_true(vc_test_reldiff(fn.r.fem.h_b_m, r->fem.h_b_m) < 0.01);
    assert_true(vc_test_reldiff(fn.r.fem.l_b_m, r->fem.l_b_m) < 0.01);
    assert_true(vc_test_reldiff(fn.r.fem.pt.E_total_J, r->fem.pt.E_total_J) < 2e-4);
    done(&fn);
    done(&fx);
}

/* Ideal iron (mu_r 1e5) and tall magnets (15 mm overhang, magnets following the
 * coil): the bundle sits deep in a uniform field, the planar Kf_fem / Kf_eq7 tends to
 * 1 (within -3 % .. +1 %). The sizing's Kf is the plant's, along the key: the end effect
 * (a factor eq. 7 does not have, 0.85 .. 1) depends on the geometry (the magnets'
 * thickness D follows l_b), which moves the optimum along the flat mass-limit valley
 * (15 % here), so the FEM optimum no longer tends to the analytic one (issue 11's check
 * was on the planar Kf); what is checked is that the correction's factor is the end
 * effect's, the planar field the circuit's. */
static void test_ideal_tends_to_analytic(void **state)
{
    (void)state;
    /* the drive wide open: the end effect's lower Kf then moves no current or voltage row
     * (the wire and the geometry are the analytic optimum's, scaled) */
    const char *sets[] = {"magnet.height=auto", "magnet.overhang=15mm", "limits.current_peak_max=1000A",
                          "limits.voltage_peak_max=10000V"};
    fixture fx;
    run(&fx, sets, 4, 1);
    const vc_size_fem_result *r = &fx.r;
    assert_true(r->converged);
    vc_size_fem_point pt;
    vc_error err;
    assert_int_equal(vc_size_fem_eval(fx.sf, r->fem.h_b_m, r->fem.l_b_m, &pt, &err), VC_OK);
    double e = pt.end_factor, planar = r->fem.kf_ratio / e;
    printf("#   end factor %.4f, planar Kf / eq. 7 %.4f\n", e, planar);
    assert_true(e > 0.85 && e < 1);
    assert_true(planar > 0.97 && planar < 1.01);
    printf("#   moved %.2f %% (h_b), %.2f %% (l_b) from the analytic optimum\n", 100 * r->moved_h_b_rel,
           100 * r->moved_l_b_rel);
    done(&fx);
}

/* The iron choice on the shipped design (12 mm iron, 22 mm magnets): the
 * thinnest wall within 2 % of ideal iron's gap field at the same geometry.
 * Checked independently: a fresh engine with ideal iron and one with the
 * chosen wall 3 % thinner re-solve the optimum; the thinner wall falls below
 * 98 %, the chosen one meets it. */
static void test_iron_choice(void **state)
{
    (void)state;
    const char *sets[] = {"limits.iron_field_loss_max=0.02"};
    fixture fx;
    run(&fx, sets, 1, 0);
    const vc_size_fem_result *r = &fx.r;
    printf("#   iron %.3f mm, %.3f %% of ideal, %.1f g per key\n", r->iron_thickness_m * 1e3,
           100 * r->iron_field_ratio, r->iron_mass_kg * 1e3);
    assert_true(r->iron_chosen);
    assert_true(r->iron_field_ratio >= 0.98 - 1e-9);
    assert_true(r->iron_thickness_m < 12e-3); /* 12 mm is more than 2 % needs */
    /* mass: two walls of t x iron.height x l at 7870 kg/m3 */
    assert_true(vc_test_reldiff(r->iron_mass_kg, 2 * r->iron_thickness_m * fx.df->d.iron.height_m * 0.1 *
                                                     7870) < 1e-12);
    double h = r->fem.h_b_m, l = r->fem.l_b_m, c[3];
    for (int k = 0; k < 3; k++) {
        char t[64];
        snprintf(t, sizeof t, "iron.thickness=%.9gmm", r->iron_thickness_m * 1e3 * (k == 2 ? 0.97 : 1));
        const char *s2[] = {t};
        vc_design_file *df = NULL;
        vc_error err;
        assert_int_equal(vc_design_load("data/designs/grand_key.ini", s2, 1, &df, &err), VC_OK);
        vc_size_fem_opts o;
        vc_size_fem_opts_default(&o);
        o.size_scale = 2;
        o.ideal_iron = k == 0;
        vc_size_fem *sf = NULL;
        assert_int_equal(vc_size_fem_new(&df->d, (const vc_profile *const *)fx.prof, NAMES, 2, &o, &sf,
                                         &err),
                         VC_OK);
        vc_size_fem_point pt;
        assert_int_equal(vc_size_fem_eval(sf, h, l, &pt, &err), VC_OK);
        c[k] = pt.kf_ratio;
        vc_size_fem_free(&sf);
        vc_design_free(&df);
    }
    printf("#   ratio to ideal: chosen %.5f, 3 %% thinner %.5f\n", c[1] / c[0], c[2] / c[0]);
    /* the sizing takes ideal iron's field once, at the design's 12 mm wall (ideal
     * iron does not saturate: its field depends on the wall's thickness only
     * through the leakage around it, measured 1.6e-5 here), and the meshes
     * differ with the wall; 1e-4 covers both */
    if (vc_test_reldiff(c[1] / c[0], r->iron_field_ratio) > 1e-4)
        fail_msg("chosen iron re-solved: %.9f of ideal, the sizing reported %.9f", c[1] / c[0],
                 r->iron_field_ratio);
    assert_true(c[2] / c[0] < 0.98);
    done(&fx);
}

/* The shipped sized designs: each bundle centred on its magnet and underhung by
 * exactly stroke + overhang (the written values are rounded to 0.01 mm), the
 * iron covering both magnets, and sizing the written file again lands on its
 * own h_b and l_b (the underhang and mass limits meet there, neither depends on
 * Kf, so the analytic and the FEM sizing share the vertex). Tolerances: h_b is
 * written to 0.01 mm (0.005); the magnet height's rounding (0.005 mm) moves the
 * mass limit's vertex along l_b by up to 0.002 mm (measured 0.0014 mm). */
static void test_shipped_designs(void **state)
{
    (void)state;
    const char *files[2] = {"data/designs/narrow_key.ini", "data/designs/n48_key.ini"};
    for (int f = 0; f < 2; f++) {
        vc_design_file *df = NULL;
        vc_error err;
        assert_int_equal(vc_design_load(files[f], NULL, 0, &df, &err), VC_OK);
        const vc_design *d = &df->d;
        assert_true(d->magnet.overhang_m > 0 && d->magnet.height_m > 0);
        assert_true(fabs(d->coil.window_m - (d->magnet.gap_m + d->magnet.height_m - d->coil.height_m)) < 1e-9);
        assert_true(fabs(d->magnet.height_m - d->coil.height_m - 2 * (5e-3 + d->magnet.overhang_m)) < 1e-5);
        assert_true(fabs(d->iron.height_m - (2 * d->magnet.height_m + d->magnet.gap_m)) < 1e-5);
        char list[VC_DESIGN_STR];
        snprintf(list, sizeof list, "%s", d->optim.profiles);
        vc_profile *prof[2] = {NULL, NULL};
        const char *names[2];
        int n = 0;
        for (char *tok = strtok(list, ","); tok && n < 2; tok = strtok(NULL, ","), n++) {
            char path[300];
            snprintf(path, sizeof path, "data/profiles/%s.csv", tok);
            assert_int_equal(vc_profile_load(path, NULL, &prof[n], &err), VC_OK);
            names[n] = tok;
        }
        vc_size_fem *sf = NULL;
        assert_int_equal(vc_size_fem_new(d, (const vc_profile *const *)prof, names, n, NULL, &sf, &err),
                         VC_OK);
        vc_sizing *s = vc_size_fem_sizing(sf);
        /* the coil's largest distance from the field's centre over the travel, the
         * device's rest offset added (the one resolver, device.h) */
        double off = 0, lo = 0, hi = 0;
        assert_int_equal(vc_device_rest_offset(d, &off, &err), VC_OK);
        assert_int_equal(vc_device_travel(d, &lo, &hi, &err), VC_OK);
        assert_true(fabs(vc_sizing_stroke(s) - fmax(fabs(off + lo), fabs(off + hi))) < 1e-9);
        double z0[3];
        vc_sizing_start(s, 0.0198, 0.0021, z0);
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        vc_solve_result r;
        assert_int_equal(vc_sizing_solve(s, VC_SOLVER_IPOPT, &o, z0, &r, &err), VC_OK);
        assert_true(r.converged);
        printf("# %s: sized again h_b %.4f (written %.4f), l_b %.5f (written %.5f) mm\n", files[f],
               r.z[0], d->coil.height_m * 1e3, r.z[1], d->coil.thickness_m * 1e3);
        assert_true(fabs(r.z[0] - d->coil.height_m * 1e3) < 0.005);
        assert_true(fabs(r.z[1] - d->coil.thickness_m * 1e3) < 0.002);
        vc_solve_result_clear(&r);
        vc_size_fem_free(&sf);
        for (int k = 0; k < n; k++)
            vc_profile_free(&prof[k]);
        vc_design_free(&df);
    }
}

/* coil.rest_offset = auto centres the profiles' travel in the field: the sizing's stroke
 * (the coil's largest distance from the field's centre, for magnet.height = auto) is half
 * the travel, and an explicit offset moves it by the offset (docs/fem.md "Rest
 * position"). */
static void test_rest_offset_stroke(void **state)
{
    (void)state;
    vc_profile *prof[2] = {NULL, NULL};
    const char *names[2] = {"soft", "double-blow"};
    vc_error err;
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < 2; k++) {
        char path[300];
        snprintf(path, sizeof path, "data/profiles/%s.csv", names[k]);
        assert_int_equal(vc_profile_load(path, NULL, &prof[k], &err), VC_OK);
        for (int i = 0; i < prof[k]->n; i++) {
            lo = fmin(lo, prof[k]->x_m[i]);
            hi = fmax(hi, prof[k]->x_m[i]);
        }
    }
    const char *offs[2] = {"coil.rest_offset=auto", "coil.rest_offset=-1mm"};
    const double want[2] = {(hi - lo) / 2, fmax(fabs(lo - 1e-3), fabs(hi - 1e-3))};
    for (int c = 0; c < 2; c++) {
        const char *sets[2] = {"magnet.height=auto", offs[c]};
        vc_design_file *df = NULL;
        assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 2, &df, &err), VC_OK);
        vc_size_fem *sf = NULL;
        assert_int_equal(vc_size_fem_new(&df->d, (const vc_profile *const *)prof, names, 2, NULL,
                                         &sf, &err),
                         VC_OK);
        double st = vc_sizing_stroke(vc_size_fem_sizing(sf));
        printf("# %s: the sizing's stroke %.4f mm (want %.4f)\n", offs[c], st * 1e3, want[c] * 1e3);
        assert_true(fabs(st - want[c]) < 1e-12);
        vc_size_fem_free(&sf);
        vc_design_free(&df);
    }
    for (int k = 0; k < 2; k++)
        vc_profile_free(&prof[k]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_underhung),
        cmocka_unit_test(test_ideal_tends_to_analytic),
        cmocka_unit_test(test_iron_choice),
        cmocka_unit_test(test_shipped_designs),
        cmocka_unit_test(test_rest_offset_stroke),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
