/* bench_size_verify.c - issue 11's "Done when" on the 12, 14 and 17 mm keys (the
 * grand key with magnet.height = auto and a 1 mm overhang, default mesh):
 *  1. `vcoil run` (vc_app_run) sizes with the FEM in the loop and writes
 *     design.sized.ini; that file's own FEM Kf (a fresh solve), R and mass (its
 *     analytic model) reproduce the E_j the sizing reported (with the wire's whole
 *     turns) within 0.5 %;
 *  2. no feasible +-2 % change of h_b or l_b, each re-solved by the FEM, lowers E_j
 *     by more than 0.3 %;
 *  3. the transient check of the written design passes, or names the limit.
 * Exit 1 when a check fails. CPU about 15 s per key.
 *   bench_size_verify [WIDTH_MM ...]   (default 12 14 17) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "core/consts.h"

static double ej_of(const vc_profile *p, double R, double Kf, double m)
{
    double s = 0;
    for (int i = 0; i + 1 < p->n; i++) { /* eq. 8, trapezoidal */
        double f0 = p->F_N[i] - m * (p->a_m_per_s2[i] + VC_G0);
        double f1 = p->F_N[i + 1] - m * (p->a_m_per_s2[i + 1] + VC_G0);
        s += 0.5 * (p->t_s[i + 1] - p->t_s[i]) * (f0 * f0 + f1 * f1);
    }
    return R / (Kf * Kf) * s;
}

static int verify(double width_mm)
{
    char w[64], dir[128];
    snprintf(w, sizeof w, "key.width=%gmm", width_mm);
    snprintf(dir, sizeof dir, "out/bench_size_verify_%g", width_mm);
    const char *sets[3] = {w, "magnet.height=auto", "magnet.overhang=1mm"};
    vc_error err;
    vc_error_clear(&err);
    vc_design_file *df = NULL;
    vc_app_run_result *r = calloc(1, sizeof *r);
    vc_size_fem *sf = NULL;
    int fails = 0;
    clock_t c0 = clock();
    if (!r || vc_design_load("data/designs/grand_key.ini", sets, 3, &df, &err) != VC_OK)
        goto bad;
    vc_app_run_opts ro = {.design = "data/designs/grand_key.ini", .out = dir};
    if (vc_app_run(df, &ro, r, &err) != VC_OK)
        goto bad;
    const vc_size_fem_result *f = r->size->fem;
    const vc_design *wd = &r->sized->d;
    printf("%g mm key: FEM optimum h_b %.4f mm, l_b %.4f mm, E_j %.6g J (centre Kf), KKT %.2g, %ld solves\n",
           width_mm, f->fem.h_b_m * 1e3, f->fem.l_b_m * 1e3, f->fem.pt.E_total_J, f->kkt_residual,
           f->fem_solves);
    /* 1. the written file's own figures */
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    vc_app_fem_result fr;
    if (vc_app_fem(wd, &fo, &fr, &err) != VC_OK)
        goto bad;
    double Kf = fr.out.Kf_N_per_A, R = fr.a.R_ohm, m = fr.a.mass_kg;
    printf("  %s: N %d, FEM Kf %.5g N/A, R %.5g ohm, mass %.5g g\n", r->sized_path, wd->coil.turns, Kf, R,
           m * 1e3);
    for (int k = 0; k < r->size->ss.np; k++) {
        double e = ej_of(r->size->ss.prof[k], R, Kf, m), e0 = f->E_j_wire_J[k];
        double d = e / e0 - 1;
        printf("    %-12s E_j %.6g J from the file, %.6g J the sizing: %+.3f %%%s\n", r->size->ss.names[k], e,
               e0, 100 * d, fabs(d) <= 5e-3 ? "" : "  MORE THAN 0.5 %");
        fails += fabs(d) > 5e-3;
    }
    /* 2. +-2 % of h_b and l_b, each re-solved by the FEM */
    const vc_profile *prof[VC_SIZE_MAX_PROFILES];
    const char *names[VC_SIZE_MAX_PROFILES];
    for (int k = 0; k < r->size->ss.np; k++) {
        prof[k] = r->size->ss.prof[k];
        names[k] = r->size->ss.names[k];
    }
    if (vc_size_fem_new(&df->d, prof, names, r->size->ss.np, NULL, &sf, &err) != VC_OK)
        goto bad;
    vc_size_fem_point p0, p;
    double h = f->fem.h_b_m, l = f->fem.l_b_m;
    if (vc_size_fem_eval(sf, h, l, &p0, &err) != VC_OK)
        goto bad;
    const double dh[4] = {1.02, 0.98, 1, 1}, dl[4] = {1, 1, 1.02, 0.98};
    const char *lab[4] = {"h_b +2 %", "h_b -2 %", "l_b +2 %", "l_b -2 %"};
    for (int q = 0; q < 4; q++) {
        if (vc_size_fem_eval(sf, h * dh[q], l * dl[q], &p, &err) != VC_OK)
            goto bad;
        double d = p.pt.E_total_J / p0.pt.E_total_J - 1;
        int feasible = p.max_violation <= 1e-9;
        int bad = feasible && d < -3e-3;
        printf("    %s: E_j %+.3f %%, %s%s\n", lab[q], 100 * d,
               feasible ? "feasible" : "infeasible (a limit is broken)", bad ? "  LOWER BY MORE THAN 0.3 %" : "");
        fails += bad;
    }
    /* 3. the transient check of what was written */
    for (int k = 0; k < r->n_profiles; k++)
        printf("    transient %s: %s\n", r->prof[k].tran_name, r->prof[k].tran.r->pass ? "pass" : "FAILS");
    if (r->checks_failed)
        printf("    failed checks: %s\n", r->advice[0] ? r->advice : "(no limit named)");
    fails += r->checks_failed && !r->advice[0];
    printf("  %.1f s CPU\n", (double)(clock() - c0) / CLOCKS_PER_SEC);
    goto done;
bad:
    fprintf(stderr, "bench_size_verify: %g mm: %s\n", width_mm, err.msg);
    fails++;
done:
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
    int fails = 0;
    if (argc > 1)
        for (int i = 1; i < argc; i++)
            fails += verify(atof(argv[i]));
    else
        for (int i = 0; i < 3; i++)
            fails += verify((double[]){12, 14, 17}[i]);
    printf("%s\n", fails ? "FAILED" : "all checks hold");
    return fails ? 1 : 0;
}
