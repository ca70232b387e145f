/* test_round_size.c - the round coil's sizing (optim/sizing.c, vc_sizing_new_round;
 * docs/round.md, "Sizing"): the scaled objective's and constraints' gradients against
 * central differences in each regime of the coil's overhang, a case with a known
 * optimum (no mass in the force, no mass limit: the winding fills the gap), and
 * `vcoil size`'s round branch on round_vca (Ipopt and NLopt agree, first-order optimal,
 * better than the design's coil, --write reads back) with its refusal of a voltage
 * limit, and `size --field fem` on it (first-order optimal for the FEM's Bl). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app.h"
#include "size/size.h"
#include "core/consts.h"
#include "core/design.h"
#include "optim/optim.h"
#include "testutil.h"

static vc_design_file *load(const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/round_vca.ini", sets, n, &df, &err) != VC_OK)
        fail_msg("load: %s", err.msg);
    return df;
}

/* A 0.2 s profile: F = 20 + 10 sin(2 pi 5 t) N, a = 30 cos(2 pi 5 t) m/s2, at rest. */
enum { NS = 201 };
static double T[NS], F[NS], A[NS], V[NS];
static void profile(vc_sizing_profile *sp, int with_a)
{
    for (int i = 0; i < NS; i++) {
        T[i] = 1e-3 * i;
        F[i] = 20 + 10 * sin(2 * VC_PI * 5 * T[i]);
        A[i] = with_a ? 30 * cos(2 * VC_PI * 5 * T[i]) : 0;
        V[i] = 0;
    }
    *sp = (vc_sizing_profile){"synthetic", NS, T, F, A, V, 1};
}

static vc_sizing *problem(const vc_design *d, int with_a, double g, double mass_max, double j_rms)
{
    vc_sizing_limits lim;
    vc_sizing_limits_from_design(d, &lim);
    lim.g_m_per_s2 = g;
    lim.stroke_m = 3e-3;
    lim.mass_max_kg = mass_max;
    lim.j_rms_max_A_per_m2 = j_rms; /* a j row, so its gradient is checked too */
    if (j_rms > 0) { /* and a voltage row, L = L0 (N / N0)^2 */
        lim.V_peak_max_V = 30;
        lim.round_L0_H = 3e-3;
        lim.round_L0_turns = 234;
    }
    vc_sizing_profile sp;
    profile(&sp, with_a);
    vc_sizing *s = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_sizing_new_round(d, &sp, 1, &lim, &s, &err) != VC_OK)
        fail_msg("vc_sizing_new_round: %s", err.msg);
    return s;
}

/* Gradient of f and of every constraint against central differences (step 1e-5 mm)
 * at heights 5 (underhung), 8 (overhung, side paths) and 11 mm (top paths linked),
 * depth 2 mm: relative 1e-6 of the largest component. */
static void test_round_size_gradient(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    vc_sizing *s = problem(&df->d, 1, VC_G0, 0.02, 8e6);
    int nc = vc_sizing_n_cons(s);
    assert_int_equal(vc_sizing_n_vars(s), 2);
    int has_v = 0;
    for (int i = 0; i < nc; i++)
        has_v |= strncmp(vc_sizing_con_name(s, i), "V_peak", 6) == 0;
    assert_true(has_v);
    vc_error err;
    vc_error_clear(&err);
    const double hs[3] = {5, 8, 11};
    for (int p = 0; p < 3; p++) {
        double z[2] = {hs[p], 2.0}, f, g[2], c[VC_SIZING_MAX_CONS], J[VC_SIZING_MAX_CONS * 2];
        assert_int_equal(vc_sizing_eval(s, z, &f, g, c, J, &err), VC_OK);
        for (int k = 0; k < 2; k++) {
            const double h = 1e-5;
            double zp[2] = {z[0], z[1]}, zm[2] = {z[0], z[1]}, fp, fm;
            double cp[VC_SIZING_MAX_CONS], cm[VC_SIZING_MAX_CONS];
            zp[k] += h;
            zm[k] -= h;
            assert_int_equal(vc_sizing_eval(s, zp, &fp, NULL, cp, NULL, &err), VC_OK);
            assert_int_equal(vc_sizing_eval(s, zm, &fm, NULL, cm, NULL, &err), VC_OK);
            double fd = (fp - fm) / (2 * h), sc = fmax(fabs(g[0]), fabs(g[1]));
            if (fabs(fd - g[k]) > 1e-6 * sc)
                fail_msg("H %g mm: df/dz%d %.10g, central difference %.10g", hs[p], k, g[k], fd);
            for (int i = 0; i < nc; i++) {
                double fdc = (cp[i] - cm[i]) / (2 * h);
                double sci = fmax(fmax(fabs(J[i * 2]), fabs(J[i * 2 + 1])), 1e-12);
                if (fabs(fdc - J[i * 2 + k]) > 1e-6 * sci)
                    fail_msg("H %g mm: d%s/dz%d %.10g, central difference %.10g", hs[p],
                             vc_sizing_con_name(s, i), k, J[i * 2 + k], fdc);
            }
        }
    }
    vc_sizing_free(&s);
    vc_design_free(&df);
}

/* With no acceleration and no gravity the mass does not enter E_j, and without a mass
 * limit R / Bl^2 falls with the depth at every height (N and the mean turn grow with
 * it, Bl as N): both solvers fill the gap, depth = r_wall - clearance - r_inner =
 * 16 - 0.4 - 12.6 = 3 mm, with the radial row active and a positive multiplier. */
static void test_round_size_fills_gap(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    const vc_design *d = &df->d;
    double want = d->round.cup_radius_m - d->round.cup_wall_m - d->coil.clearance_m -
                  (d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m);
    assert_true(fabs(want - 3e-3) < 1e-12);
    vc_sizing *s = problem(d, 0, 0.0, 1.0, 0.0);
    vc_error err;
    vc_error_clear(&err);
    double Ej[2];
    for (int k = 0; k < 2; k++) {
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        o.skip_global = 1;
        double z0[3];
        vc_sizing_start(s, 8e-3, 1.5e-3, z0);
        vc_solve_result r;
        memset(&r, 0, sizeof r);
        assert_int_equal(vc_sizing_solve(s, (vc_solver_kind)k, &o, z0, &r, &err), VC_OK);
        if (!r.converged)
            fail_msg("%s: %s", vc_solver_kind_str((vc_solver_kind)k), r.status_msg);
        if (vc_test_reldiff(r.z[1] * 1e-3, want) > 1e-6)
            fail_msg("%s: depth %.9g mm, the gap leaves %.9g mm", vc_solver_kind_str((vc_solver_kind)k),
                     r.z[1], want * 1e3);
        assert_string_equal(vc_sizing_con_name(s, 0), "radial");
        assert_true(r.lambda[0] > 0);
        assert_true(r.kkt_residual < 1e-5);
        Ej[k] = r.f;
        vc_solve_result_clear(&r);
    }
    assert_true(vc_test_reldiff(Ej[0], Ej[1]) < 1e-4);
    vc_sizing_free(&s);
    vc_design_free(&df);
}

/* `vcoil size` on round_vca, both solvers: every problem converged, KKT residual
 * below 1e-5, Ipopt and NLopt E_j within 1e-4, the optimum feasible and better than
 * the design's own coil; --write's file holds the optimum to 1 nm; a voltage limit
 * refused. */
static void test_round_size_app(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    vc_app_size_opts o;
    memset(&o, 0, sizeof o);
    o.optimizer = 2;
    vc_size_result *r = calloc(1, sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_size(df, &o, r, &err) != VC_OK)
        fail_msg("size: %s", err.msg);
    assert_true(r->round && r->complete && !r->infeasible);
    assert_int_equal(r->n_runs, 3);
    for (int k = 0; k < r->n_runs; k++) {
        const vc_size_run *run = &r->run[k];
        for (int q = 0; q < 2; q++) {
            assert_true(run->opt[q].ok && run->opt[q].r.converged);
            assert_true(run->opt[q].r.kkt_residual < 1e-5);
            assert_true(run->opt[q].r.max_violation <= 1e-6);
        }
        double a = run->opt[0].pt.E_total_J, b = run->opt[1].pt.E_total_J;
        if (vc_test_reldiff(a, b) > 1e-4)
            fail_msg("%s: Ipopt %.8g J, NLopt %.8g J", run->name, a, b);
        vc_sizing_point pd;
        assert_int_equal(vc_sizing_point_eval(run->s, df->d.round.coil_height_m,
                                              df->d.round.coil_depth_m, &pd, &err),
                         VC_OK);
        assert_true(a < pd.E_total_J);
    }
    /* --write: the file holds the optimum's height and depth (down to 1 nm) and reads back */
    char path[64];
    snprintf(path, sizeof path, "/tmp/vctest_round_size_%ld.ini", (long)getpid());
    o.write = path;
    o.optimizer = 0; /* NLopt alone: the agreement is checked above */
    vc_size_free(r);
    if (vc_app_size(df, &o, r, &err) != VC_OK)
        fail_msg("size --write: %s", err.msg);
    vc_design_file *w = NULL;
    if (vc_design_load(path, NULL, 0, &w, &err) != VC_OK)
        fail_msg("reading back %s: %s", path, err.msg);
    const vc_sizing_point *best = &r->best->pt;
    assert_true(fabs(w->d.round.coil_height_m - best->h_b_m) <= 1.01e-9);
    assert_true(fabs(w->d.round.coil_depth_m - best->l_b_m) <= 1.01e-9);
    assert_true(w->d.round.coil_depth_m <= best->l_b_m && w->d.round.coil_height_m <= best->h_b_m);
    vc_design_free(&w);
    remove(path);
    o.write = NULL;
    vc_size_free(r);
    vc_design_free(&df);
    free(r);
}

/* limits.voltage_peak_max on round_vca (30 V, below the unconstrained optimum's
 * double-blow peak): L is the FEM's Le at the design scaled as N^2 (checked against the
 * FEM's L0 and turns), the V_peak row is active at the optimum (zero to 1e-6, positive
 * multiplier) and E_j is above the unconstrained optimum's; Ipopt and NLopt agree. */
static void test_round_size_voltage(void **state)
{
    (void)state;
    const char *vset[] = {"limits.voltage_peak_max=30 V"};
    vc_design_file *df = load(vset, 1);
    vc_app_size_opts o;
    memset(&o, 0, sizeof o);
    o.optimizer = 2;
    vc_size_result *r = calloc(1, sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_size(df, &o, r, &err) != VC_OK)
        fail_msg("size: %s", err.msg);
    assert_true(r->complete && !r->infeasible);
    vc_fem_round_out out;
    double z; /* the coil at rest, from the field's centre */
    assert_int_equal(vc_device_field_position(&df->d, 0.0, &z, &err), VC_OK);
    assert_int_equal(vc_fem_round_solve(&df->d, z, 0, 0, &out, &err), VC_OK);
    assert_true(r->lim.round_L0_H == out.L_incremental_H && r->lim.round_L0_turns == out.turns);
    const vc_size_run *run = &r->run[r->n_runs - 1];
    const vc_size_optimum *op = &run->opt[0];
    double n = op->pt.act.N / out.turns;
    if (vc_test_reldiff(op->pt.act.L_H, out.L_incremental_H * n * n) > 1e-12)
        fail_msg("L %.9g H, L0 (N/N0)^2 %.9g H", op->pt.act.L_H, out.L_incremental_H * n * n);
    int iv = -1;
    for (int i = 0; i < vc_sizing_n_cons(run->s); i++)
        if (strcmp(vc_sizing_con_name(run->s, i), "V_peak[double-blow]") == 0)
            iv = i;
    assert_true(iv >= 0);
    for (int q = 0; q < 2; q++) {
        assert_true(run->opt[q].r.converged && run->opt[q].r.kkt_residual < 1e-5);
        assert_true(fabs(run->opt[q].r.c[iv]) < 1e-6 && run->opt[q].r.lambda[iv] > 0);
    }
    if (vc_test_reldiff(run->opt[0].pt.E_total_J, run->opt[1].pt.E_total_J) > 1e-4)
        fail_msg("Ipopt %.8g J, NLopt %.8g J", run->opt[0].pt.E_total_J, run->opt[1].pt.E_total_J);
    double E_v = run->opt[0].pt.E_total_J;
    vc_size_free(r);
    vc_design_free(&df);
    /* without the limit (NLopt alone) the optimum is better: the limit binds */
    df = load(NULL, 0);
    o.optimizer = 0;
    if (vc_app_size(df, &o, r, &err) != VC_OK)
        fail_msg("size: %s", err.msg);
    assert_true(E_v > r->best->pt.E_total_J * 1.01);
    vc_size_free(r);
    free(r);
    vc_design_free(&df);
}

/* Bl at x from rest, linear in the stroke's table, held beyond its ends. */
static double bl_at(const vc_device_round_stroke_result *s, double x)
{
    if (x <= s->x_m[0])
        return s->Bl_N_per_A[0];
    for (int i = 0; i + 1 < s->n; i++)
        if (x <= s->x_m[i + 1]) {
            double t = (x - s->x_m[i]) / (s->x_m[i + 1] - s->x_m[i]);
            return s->Bl_N_per_A[i] + t * (s->Bl_N_per_A[i + 1] - s->Bl_N_per_A[i]);
        }
    return s->Bl_N_per_A[s->n - 1];
}

/* `vcoil size --field fem` on round_vca (Ipopt, the design's mesh: 48 solves, ~4 s; the
 * analytic start with the travel centred sits 25 % above the FEM's height, on the mass
 * row, and the NLopt start's loop stops at the FEM's resolution with KKT 4.6e-3):
 * converged with the FEM-gradient KKT residual below the flat loop's tolerance, E_j
 * no higher than the FEM's at the analytic optimum; re-solving the optimum by the FEM
 * (a new vc_size_fem) gives the reported E_j, and the reported Bl at rest is the FEM's
 * Bl per turn times the sizing's continuous turns. */
static void test_round_size_fem(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    vc_app_size_opts o;
    memset(&o, 0, sizeof o);
    o.optimizer = 1;
    o.field_set = 1;
    o.field = VC_FIELD_FEM;
    vc_size_result *r = calloc(1, sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_size(df, &o, r, &err) != VC_OK)
        fail_msg("size --field fem: %s", err.msg);
    assert_true(r->round && r->complete && r->fem && r->fem->converged);
    vc_size_fem_opts fo;
    vc_size_fem_opts_default(&fo);
    const vc_size_fem_result *f = r->fem;
    assert_true(f->kkt_residual < fo.kkt_tol && f->fem.max_violation <= 1e-6);
    assert_true(f->fem.pt.E_total_J <= f->E_fem_at_analytic_J);
    assert_true(f->fem_solves > 3);
    const vc_profile *prof[VC_SIZE_MAX_PROFILES];
    const char *names[VC_SIZE_MAX_PROFILES];
    for (int k = 0; k < r->ss.np; k++) {
        prof[k] = r->ss.prof[k];
        names[k] = r->ss.names[k];
    }
    vc_size_fem *sf = NULL;
    if (vc_size_fem_new(&df->d, prof, names, r->ss.np, &fo, &sf, &err) != VC_OK)
        fail_msg("vc_size_fem_new: %s", err.msg);
    vc_size_fem_point p;
    if (vc_size_fem_eval(sf, f->fem.h_b_m, f->fem.l_b_m, &p, &err) != VC_OK)
        fail_msg("re-solve: %s", err.msg);
    if (vc_test_reldiff(p.pt.E_total_J, f->fem.pt.E_total_J) > 1e-12)
        fail_msg("E_j re-solved %.12g J, reported %.12g J", p.pt.E_total_J, f->fem.pt.E_total_J);
    vc_size_fem_free(&sf);
    vc_design dd = df->d;
    dd.round.coil_height_m = f->fem.h_b_m;
    /* the room 16 - 0.4 - 12.6 mm, as the loop meets the wall (the mesh moves with 1e-16 m) */
    const vc_design *d = &df->d;
    double room = d->round.cup_radius_m - d->round.cup_wall_m - d->coil.clearance_m -
                  (d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m);
    dd.round.coil_depth_m = fmin(f->fem.l_b_m, room);
    dd.coil.turns = 0;
    vc_fem_round_out out;
    if (vc_fem_round_solve(&dd, 0, 0, 0, &out, &err) != VC_OK)
        fail_msg("round FEM: %s", err.msg);
    double bl = out.Kf_N_per_A / out.turns * f->fem.pt.act.N;
    if (vc_test_reldiff(bl, f->fem.pt.act.Kf_N_per_A) > 1e-9)
        fail_msg("Bl at rest %.9g N/A, the FEM's per turn x N %.9g N/A", f->fem.pt.act.Kf_N_per_A, bl);
    vc_size_free(r);
    free(r);
    vc_design_free(&df);
}

/* The written design's own E_j with Bl(x) (test_round_size_fem_voltage). */
static double written_E_j(const vc_design *d, const vc_profile *const *prof, int np)
{
    vc_error err;
    vc_error_clear(&err);
    /* the written file's own E_j: its whole turns (written, and the FEM's), R and mass of
     * the winding it describes, Bl(x) from a fresh FEM stroke of it (the device's, 11
     * positions over the travel from rest, linear between them; the sizing's own grid is
     * 5 points), F_act = F - m (a + g) integrated by the trapezoidal rule along each
     * profile's x(t) (paper eqs. 4-5 with Kf = Bl(x)) */
    assert_true(d->coil.turns > 0);
    vc_fem_round_out fo_w;
    if (vc_fem_round_solve(d, 0, 0, 0, &fo_w, &err) != VC_OK)
        fail_msg("round FEM of the written design: %s", err.msg);
    assert_true(fo_w.turns == d->coil.turns);
    double lo, hi;
    vc_profile_travel(prof, np, &lo, &hi);
    vc_device_stroke_opts so;
    memset(&so, 0, sizeof so);
    so.zero_current = 1;
    so.x_from_m = lo;
    so.x_to_m = hi;
    so.steps = 11;
    vc_device_round_stroke_result *sr = calloc(1, sizeof *sr);
    if (vc_device_round_stroke(d, &so, sr, &err) != VC_OK)
        fail_msg("stroke of the written design: %s", err.msg);
    vc_actuator_round aw;
    assert_int_equal(vc_actuator_round_eval(d, d->round.coil_depth_m, d->round.coil_height_m,
                                            0, &aw, NULL, NULL, &err),
                     VC_OK);
    vc_sizing_limits lim;
    vc_sizing_limits_from_design(d, &lim);
    double E = 0;
    for (int k = 0; k < np; k++) {
        const vc_profile *q = prof[k];
        double I = 0;
        for (int i = 0; i + 1 < q->n; i++) {
            double f0 = (q->F_N[i] - aw.mass_kg * (q->a_m_per_s2[i] + lim.g_m_per_s2)) /
                        bl_at(sr, q->x_m[i]);
            double f1 = (q->F_N[i + 1] - aw.mass_kg * (q->a_m_per_s2[i + 1] + lim.g_m_per_s2)) /
                        bl_at(sr, q->x_m[i + 1]);
            I += 0.5 * (q->t_s[i + 1] - q->t_s[i]) * (f0 * f0 + f1 * f1);
        }
        E += aw.R_ohm * I;
    }
    free(sr);
    return E;
}

/* `vcoil size --field fem --set limits.voltage_peak_max=30V --write` on round_vca: the
 * loop converges (the V_peak row active within the round FEM's noise, KKT residual
 * below the tolerance; it stopped at 0.083 when the check took only rows within 1e-6),
 * the V_peak row holds a positive multiplier, and the written file, re-solved by the
 * FEM at its own winding, is within the voltage limit. */
static void test_round_size_fem_voltage(void **state)
{
    (void)state;
    const char *vset[] = {"limits.voltage_peak_max=30 V"};
    vc_design_file *df = load(vset, 1);
    char path[64];
    snprintf(path, sizeof path, "/tmp/vctest_round_fem_v_%ld.ini", (long)getpid());
    vc_app_size_opts o;
    memset(&o, 0, sizeof o);
    o.field_set = 1;
    o.field = VC_FIELD_FEM;
    o.write = path;
    vc_size_result *r = calloc(1, sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_size(df, &o, r, &err) != VC_OK)
        fail_msg("size --field fem at 30 V: %s", err.msg);
    vc_size_fem_opts fo;
    vc_size_fem_opts_default(&fo);
    const vc_size_fem_result *f = r->fem;
    assert_true(r->round && f && f->converged);
    if (!(f->kkt_residual < fo.kkt_tol))
        fail_msg("KKT residual %.3g (%s)", f->kkt_residual, f->status);
    vc_design_file *w = NULL;
    if (vc_design_load(path, NULL, 0, &w, &err) != VC_OK)
        fail_msg("reading back %s: %s", path, err.msg);
    assert_true(fabs(w->d.round.coil_height_m - f->written.h_b_m) <= 1.01e-9);
    assert_true(fabs(w->d.round.coil_depth_m - f->written.l_b_m) <= 1.01e-9);
    assert_true(w->d.limits.voltage_peak_max_V == 30);
    const vc_profile *prof[VC_SIZE_MAX_PROFILES];
    const char *names[VC_SIZE_MAX_PROFILES];
    for (int k = 0; k < r->ss.np; k++) {
        prof[k] = r->ss.prof[k];
        names[k] = r->ss.names[k];
    }
    vc_size_fem *sf = NULL;
    if (vc_size_fem_new(&w->d, prof, names, r->ss.np, &fo, &sf, &err) != VC_OK)
        fail_msg("vc_size_fem_new on the written design: %s", err.msg);
    vc_size_fem_point p;
    if (vc_size_fem_eval(sf, w->d.round.coil_height_m, w->d.round.coil_depth_m, &p, &err) != VC_OK)
        fail_msg("re-solve: %s", err.msg);
    const vc_sizing *s = vc_size_fem_sizing(sf);
    int iv = -1;
    for (int i = 0; i < vc_sizing_n_cons(s); i++)
        if (strcmp(vc_sizing_con_name(s, i), "V_peak[double-blow]") == 0)
            iv = i;
    assert_true(iv >= 0 && f->lambda[iv] > 0);
    if (!(p.max_violation <= 1e-6))
        fail_msg("the written design violates a limit by %.3g (scaled)", p.max_violation);
    double E = written_E_j(&w->d, prof, r->ss.np);
    if (vc_test_reldiff(E, f->written.pt.E_total_J) > 5e-3)
        fail_msg("the written design's E_j %.6g J, reported %.6g J", E, f->written.pt.E_total_J);
    printf("# round 30 V: height %.4f mm depth %.4f mm, E_j %.5g J (the written file's own, %d "
           "turns: %.5g J), KKT %.2g, %d iterations, %ld solves; the written design's largest "
           "row %.3g\n",
           f->written.h_b_m * 1e3, f->written.l_b_m * 1e3, f->written.pt.E_total_J,
           w->d.coil.turns, E, f->kkt_residual, f->iterations, f->fem_solves, p.max_violation);
    vc_size_fem_free(&sf);
    vc_design_free(&w);
    remove(path);
    vc_size_free(r);
    free(r);
    vc_design_free(&df);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_size_gradient),
        cmocka_unit_test(test_round_size_fills_gap),
        cmocka_unit_test(test_round_size_app),
        cmocka_unit_test(test_round_size_fem),
        cmocka_unit_test(test_round_size_voltage),
        cmocka_unit_test(test_round_size_fem_voltage),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
