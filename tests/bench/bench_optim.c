/* bench_optim.c - evaluations and time to the optimum for Ipopt, NLopt local
 * (SLSQP from the design point) and NLopt global (CRS2 and ISRES, the genetic-
 * algorithm stand-ins, then SLSQP), side by side, with ratios to Ipopt (the
 * reference run of this same invocation). Prints; asserts nothing. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <gsl/gsl_errno.h>

#include "core/consts.h"
#include "core/design.h"
#include "optim/optim.h"

enum { NS = 5001 };
static double T_[2][NS], X_[2][NS], V_[2][NS], A_[2][NS], F_[2][NS];

/* Two stroke-like profiles (0.2 s and 0.5 s) with force bursts, as in test_optim. */
static void make(int k, double T, double Fp)
{
    for (int i = 0; i < NS; i++) {
        double t = T * i / (NS - 1), w = 2 * VC_PI / T;
        T_[k][i] = t;
        X_[k][i] = 3e-3 * (1 - cos(w * t));
        V_[k][i] = 3e-3 * w * sin(w * t);
        A_[k][i] = 3e-3 * w * w * cos(w * t);
        double u = (t - 0.3 * T) / (0.02 * T), u2 = (t - 0.7 * T) / (0.03 * T);
        F_[k][i] = 2 + Fp * exp(-u * u) + 0.5 * Fp * exp(-u2 * u2);
    }
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    vc_design_file *df = NULL;
    vc_error err;
    if (vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err) != VC_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    make(0, 0.2, 30);
    make(1, 0.5, 50);
    vc_sizing_profile sp[2] = {{"soft-like", NS, T_[0], F_[0], A_[0], V_[0], 1},
                               {"blow-like", NS, T_[1], F_[1], A_[1], V_[1], 1}};
    vc_actuator_params p;
    vc_sizing_limits lim;
    vc_actuator_params_from_design(&df->d, &p, NULL, NULL);
    vc_sizing_limits_from_design(&df->d, &lim);
    vc_sizing *s = NULL;
    if (vc_sizing_new(&p, sp, 2, &lim, &s, &err) != VC_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    struct {
        const char *name;
        vc_solver_kind k;
        int skip_global;
        vc_global_kind g;
    } runs[4] = {{"ipopt", VC_SOLVER_IPOPT, 0, VC_GLOBAL_CRS2},
                 {"nlopt local (SLSQP)", VC_SOLVER_NLOPT, 1, VC_GLOBAL_CRS2},
                 {"nlopt global CRS2 + SLSQP", VC_SOLVER_NLOPT, 0, VC_GLOBAL_CRS2},
                 {"nlopt global ISRES + SLSQP", VC_SOLVER_NLOPT, 0, VC_GLOBAL_ISRES}};
    double t_ref = 0, e_ref = 0, E_ref = 0;
    printf("sizing benchmark: 2 profiles x %d samples, default design bounds, sum objective\n", NS);
    printf("%-28s %8s %8s %10s %10s %14s %10s %9s\n", "solver", "evals", "global", "time ms",
           "x ipopt", "E_j J", "rel diff", "evals x");
    for (int r = 0; r < 4; r++) {
        vc_solve_opts o;
        vc_solve_opts_default(&o);
        o.skip_global = runs[r].skip_global;
        o.global = runs[r].g;
        double z0[3];
        vc_sizing_start(s, df->d.coil.height_m, df->d.coil.thickness_m, z0);
        /* best of 5 repetitions for the time */
        double best_t = INFINITY;
        vc_solve_result res;
        memset(&res, 0, sizeof res);
        for (int rep = 0; rep < 5; rep++) {
            vc_solve_result_clear(&res);
            if (vc_sizing_solve(s, runs[r].k, &o, z0, &res, &err) != VC_OK) {
                fprintf(stderr, "%s: %s\n", runs[r].name, err.msg);
                return 1;
            }
            best_t = fmin(best_t, res.time_s);
        }
        vc_sizing_point pt;
        vc_sizing_point_eval(s, res.z[0] * 1e-3, res.z[1] * 1e-3, &pt, &err);
        if (r == 0) {
            t_ref = best_t;
            e_ref = (double)res.evaluations;
            E_ref = pt.E_total_J;
        }
        printf("%-28s %8ld %8ld %10.3f %10.2f %14.10g %10.2e %9.1f%s\n", runs[r].name, res.evaluations,
               res.global_evaluations, best_t * 1e3, best_t / t_ref, pt.E_total_J,
               fabs(pt.E_total_J - E_ref) / E_ref, (double)res.evaluations / e_ref,
               res.converged ? "" : "  (not converged)");
        vc_solve_result_clear(&res);
    }
    vc_sizing_free(&s);
    vc_design_free(&df);
    return 0;
}
