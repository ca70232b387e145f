/* bench_size_verify.c - issue 22's "Done when" on the 12, 14 and 17 mm keys
 * (`vcoil size data/designs/grand_key.ini --set key.width=W --field fem --write S.ini`,
 * run through `vcoil run`'s pipeline, vc_app_run, default mesh):
 *  1. the written file's own FEM Kf at rest (a fresh solve, the plant's with the end
 *     effect), Kf(x) along each profile's x(t) (a fresh grid of 21 points over the
 *     travel, taken relative to rest), R and mass (its analytic model, whole turns)
 *     reproduce the E_j the sizing reported within 0.5 %;
 *  2. no feasible +-2 % step of h_b or l_b (same wire, turns scaled with the bundle
 *     area: the wire's problem at wire.space_factor), and no neighbouring wire of the
 *     table at the written bundle, lowers E_j by more than 0.3 %;
 *  3. the transient check of the written design passes, and the sizing's peak current
 *     with the loop's response (docs/sizing.md, "The loop's current") is the
 *     transient's within 2 %.
 * Exit 1 when a check fails.
 *   bench_size_verify [WIDTH_MM ...] [section.key=value ...]   (default 12 14 17) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "core/consts.h"

enum { NG = 21 };

/* kr on NG points over [x0, x1], linear between, held beyond. */
static double kr_at(const double *kr, double x0, double x1, double x)
{
    double u = fmin(fmax((x - x0) / (x1 - x0) * (NG - 1), 0), NG - 1);
    int j = u >= NG - 1 ? NG - 2 : (int)u;
    return kr[j] + (kr[j + 1] - kr[j]) * (u - j);
}

/* eq. 8 with Kf(x(t)) = Kf_rest kr(x) / kr(0): Kf_rest the FEM's at rest (x = 0), kr the
 * grid's Kf(x) relative to the field's centre. */
static double ej_of(const vc_profile *p, double R, double Kf_rest, const double *kr, double x0, double x1,
                    double m)
{
    double s = 0, prev = 0, k0 = kr_at(kr, x0, x1, 0);
    for (int i = 0; i < p->n; i++) {
        double k = Kf_rest * kr_at(kr, x0, x1, p->x_m[i]) / k0;
        double fa = p->F_N[i] - m * (p->a_m_per_s2[i] + VC_G0), q = R * fa * fa / (k * k);
        if (i > 0)
            s += 0.5 * (p->t_s[i] - p->t_s[i - 1]) * (q + prev);
        prev = q;
    }
    return s;
}

/* 1. the written file's own figures against the sizing's E_j; *sf: the sizing on the
 * written design for the steps of 2 (the caller frees it). */
static int check_file(const vc_app_run_result *r, vc_size_fem **sf, vc_error *err)
{
    const vc_size_fem_result *f = r->size->fem;
    const vc_design *wd = &r->sized->d;
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    vc_app_fem_result fr;
    if (vc_app_fem(wd, &fo, &fr, err) != VC_OK)
        return -1;
    double Kf = fr.out.Kf_end_N_per_A, R = fr.a.R_ohm, m = fr.a.mass_kg; /* the plant's, at rest */
    printf("  %s: N %d, FEM Kf %.5g N/A at rest (along the key), R %.5g ohm, mass %.5g g\n", r->sized_path,
           wd->coil.turns, Kf, R, m * 1e3);
    const vc_profile *prof[VC_SIZE_MAX_PROFILES];
    const char *names[VC_SIZE_MAX_PROFILES];
    double x0 = 0, x1 = 0, xg[NG], kr[NG];
    for (int k = 0; k < r->size->ss.np; k++) {
        prof[k] = r->size->ss.prof[k];
        names[k] = r->size->ss.names[k];
        for (int i = 0; i < prof[k]->n; i++) {
            x0 = fmin(x0, prof[k]->x_m[i]);
            x1 = fmax(x1, prof[k]->x_m[i]);
        }
    }
    for (int i = 0; i < NG; i++)
        xg[i] = x0 + (x1 - x0) * i / (NG - 1);
    if (vc_size_fem_new(wd, prof, names, r->size->ss.np, NULL, sf, err) != VC_OK ||
        vc_size_fem_stroke(*sf, wd->coil.height_m, wd->coil.thickness_m, xg, NG, kr, err) != VC_OK)
        return -1;
    int fails = 0;
    for (int k = 0; k < r->size->ss.np; k++) {
        double e = ej_of(prof[k], R, Kf, kr, x0, x1, m), e0 = f->E_j_stroke_J[k];
        double d = e / e0 - 1;
        printf("    %-12s E_j %.6g J from the file, %.6g J the sizing: %+.3f %%%s\n", names[k], e, e0,
               100 * d, fabs(d) <= 5e-3 ? "" : "  MORE THAN 0.5 %");
        fails += fabs(d) > 5e-3;
    }
    return fails;
}

/* One step's verdict: lower by more than 0.3 % and feasible is a failure. */
static int step_verdict(const char *what, const vc_size_fem_point *p, const vc_size_fem_point *p0)
{
    double d = p->pt.E_total_J / p0->pt.E_total_J - 1;
    int feasible = p->max_violation <= 1e-9, bad = feasible && d < -3e-3;
    printf("    %s: E_j %+.3f %%, %s%s\n", what, 100 * d, feasible ? "feasible" : "infeasible (a limit is broken)",
           bad ? "  LOWER BY MORE THAN 0.3 %" : "");
    return bad;
}

/* 2. +-2 % of h_b and l_b (the wire's problem: turns scaled with the bundle area), each
 * re-solved by the FEM with Kf(x), and the neighbouring wires at the written bundle. */
static int check_steps(vc_size_fem *sf, const vc_design *wd, const vc_size_fem_result *f, vc_error *err)
{
    vc_size_fem_point p0, p;
    double h = wd->coil.height_m, l = wd->coil.thickness_m;
    int kw = -1, nw = 0, fails = 0;
    if (vc_size_fem_use_wire(sf, wd->coil.wire_diameter_m, &kw, &nw, err) != VC_OK ||
        vc_size_fem_eval(sf, h, l, &p0, err) != VC_OK)
        return -1;
    printf("    at the written bundle, the wire's continuous turns: E_j %.6g J (written %.6g J)\n",
           p0.pt.E_total_J, f->E_stroke_total_J);
    const double dh[4] = {1.02, 0.98, 1, 1}, dl[4] = {1, 1, 1.02, 0.98};
    const char *lab[4] = {"h_b +2 %", "h_b -2 %", "l_b +2 %", "l_b -2 %"};
    for (int q = 0; q < 4; q++) {
        if (vc_size_fem_eval(sf, h * dh[q], l * dl[q], &p, err) != VC_OK)
            return -1;
        fails += step_verdict(lab[q], &p, &p0);
    }
    for (int q = -1; q <= 1; q += 2) {
        double dn, don;
        char what[64];
        if (kw + q < 0 || kw + q >= nw)
            continue;
        vc_size_fem_wire(sf, kw + q, &dn, &don);
        if (vc_size_fem_use_wire(sf, dn, NULL, NULL, err) != VC_OK || vc_size_fem_eval(sf, h, l, &p, err) != VC_OK)
            return -1;
        snprintf(what, sizeof what, "wire %.3g mm", dn * 1e3);
        fails += step_verdict(what, &p, &p0);
    }
    return fails;
}

/* 3. the transient check of what was written, and its peak current against the
 * sizing's (the open loop's F_act / Kf(x) times the loop's factor). */
static int check_transients(const vc_app_run_result *r)
{
    const vc_size_fem_result *f = r->size->fem;
    double i_tran = 0;
    for (int k = 0; k < r->n_profiles; k++) {
        printf("    transient %s: %s, i peak %.4g A\n", r->prof[k].tran_name,
               r->prof[k].tran.r->pass ? "pass" : "FAILS", r->prof[k].tran.r->i_peak_A);
        i_tran = fmax(i_tran, r->prof[k].tran.r->i_peak_A);
    }
    double d = f->i_peak_loop_A / i_tran - 1;
    int bad = !(fabs(d) <= 0.02);
    printf("    peak current: the sizing's %.4g A (open loop %.4g A x the loop's %.4f; its loop on the written "
           "design %.4g A, %d runs), the transient's %.4g A: %+.2f %%%s\n",
           f->i_peak_loop_A, f->i_peak_open_A, f->loop_factor, f->i_peak_closed_A, f->loop_rounds, i_tran,
           100 * d, bad ? "  MORE THAN 2 %" : "");
    if (r->checks_failed)
        printf("    failed checks: %s\n", r->advice[0] ? r->advice : "(no limit named)");
    return r->checks_failed + bad;
}

static const char *const *g_sets;
static int g_n_sets;

static int verify(double width_mm)
{
    char w[64], dir[128];
    snprintf(w, sizeof w, "key.width=%gmm", width_mm);
    snprintf(dir, sizeof dir, "out/bench_size_verify_%g", width_mm);
    const char *sets[16] = {w};
    int ns = 1, fails = 0, f1 = -1;
    for (int i = 0; i < g_n_sets && ns < 16; i++)
        sets[ns++] = g_sets[i];
    vc_error err;
    vc_error_clear(&err);
    vc_design_file *df = NULL;
    vc_app_run_result *r = calloc(1, sizeof *r);
    vc_size_fem *sf = NULL;
    clock_t c0 = clock();
    vc_app_run_opts ro = {.design = "data/designs/grand_key.ini", .out = dir};
    if (r && vc_design_load("data/designs/grand_key.ini", sets, ns, &df, &err) == VC_OK &&
        vc_app_run(df, &ro, r, &err) == VC_OK) {
        const vc_size_fem_result *f = r->size->fem;
        printf("%g mm key: written h_b %.4f mm, l_b %.4f mm, %.3g mm x %d turns, E_j %.6g J with Kf(x) "
               "(%.6g J centre Kf), X_Bl %.3g mm, KKT %.2g, %ld solves\n",
               width_mm, f->written.h_b_m * 1e3, f->written.l_b_m * 1e3, f->wire.d_m * 1e3, f->wire.N,
               f->E_stroke_total_J, f->E_centre_total_J, f->x_bl_m * 1e3, f->kkt_residual, f->fem_solves);
        f1 = check_file(r, &sf, &err);
        int f2 = f1 >= 0 ? check_steps(sf, &r->sized->d, f, &err) : -1;
        fails = f1 < 0 || f2 < 0 ? -1 : f1 + f2 + check_transients(r);
        printf("  %.1f s CPU\n", (double)(clock() - c0) / CLOCKS_PER_SEC);
    }
    if (!r || fails < 0 || f1 < 0) {
        fprintf(stderr, "bench_size_verify: %g mm: %s\n", width_mm, err.msg);
        fails = 1;
    }
    vc_size_fem_free(&sf);
    if (r)
        vc_app_run_free(r);
    free(r);
    vc_design_free(&df);
    return fails;
}
int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    int fails = 0, nw = 0;
    double widths[16];
    const char *sets[16];
    for (int i = 1; i < argc; i++) {
        if (strchr(argv[i], '=') && g_n_sets < 16)
            sets[g_n_sets++] = argv[i];
        else if (nw < 16)
            widths[nw++] = atof(argv[i]);
    }
    g_sets = sets;
    for (int i = 0; nw == 0 && i < 3; i++)
        widths[nw++] = (double[]){12, 14, 17}[i];
    for (int i = 0; i < nw; i++)
        fails += verify(widths[i]);
    printf("%s\n", fails ? "FAILED" : "all checks hold");
    return fails ? 1 : 0;
}
