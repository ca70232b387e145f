/* solver_ipopt.c - the Ipopt adapter (3.11 C interface): interior point with exact
 * first derivatives and a limited-memory quasi-Newton Hessian. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <IpStdCInterface.h>

#include "optim/optim_int.h"

static Bool cb_f(Index n, Number *x, Bool new_x, Number *obj, UserDataPtr ud)
{
    (void)n;
    (void)new_x;
    sz_run *run = ud;
    if (vc_sz_run_eval(run, x) != 0)
        return 0;
    *obj = run->f;
    return 1;
}

static Bool cb_grad(Index n, Number *x, Bool new_x, Number *g, UserDataPtr ud)
{
    (void)new_x;
    sz_run *run = ud;
    if (vc_sz_run_eval(run, x) != 0)
        return 0;
    memcpy(g, run->grad, (size_t)n * sizeof *g);
    return 1;
}

static Bool cb_g(Index n, Number *x, Bool new_x, Index m, Number *g, UserDataPtr ud)
{
    (void)n;
    (void)new_x;
    sz_run *run = ud;
    if (vc_sz_run_eval(run, x) != 0)
        return 0;
    memcpy(g, run->c, (size_t)m * sizeof *g);
    return 1;
}

/* Dense Jacobian: entry k = i * n + j is dc_i / dz_j. */
static Bool cb_jac(Index n, Number *x, Bool new_x, Index m, Index nele, Index *iRow, Index *jCol,
                   Number *values, UserDataPtr ud)
{
    (void)new_x;
    (void)nele;
    sz_run *run = ud;
    if (!values) {
        for (Index i = 0; i < m; i++)
            for (Index j = 0; j < n; j++) {
                iRow[i * n + j] = i;
                jCol[i * n + j] = j;
            }
        return 1;
    }
    if (vc_sz_run_eval(run, x) != 0)
        return 0;
    memcpy(values, run->jac, (size_t)(m * n) * sizeof *values);
    return 1;
}

/* Never called with the limited-memory Hessian, but Ipopt 3.11's C interface
 * refuses a NULL callback when the problem is created (whatever the option says). */
static Bool cb_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m, Number *lambda,
                 Bool new_lambda, Index nele, Index *iRow, Index *jCol, Number *values,
                 UserDataPtr ud)
{
    (void)n;
    (void)x;
    (void)new_x;
    (void)obj_factor;
    (void)m;
    (void)lambda;
    (void)new_lambda;
    (void)nele;
    (void)iRow;
    (void)jCol;
    (void)values;
    (void)ud;
    return 0;
}

static const char *status_text(int s)
{
    switch (s) {
    case 0: return "solve succeeded";
    case 1: return "solved to acceptable level";
    case 2: return "infeasible problem detected";
    case 3: return "search direction becomes too small";
    case 4: return "diverging iterates";
    case 5: return "evaluation cap (optim.max_eval) reached";
    case 6: return "feasible point found";
    case -1: return "maximum iterations exceeded";
    case -2: return "restoration failed";
    case -3: return "error in step computation";
    case -4: return "maximum CPU time exceeded";
    case -10: return "not enough degrees of freedom";
    case -11: return "invalid problem definition";
    case -12: return "invalid option";
    case -13: return "invalid number detected";
    default: return "internal error";
    }
}

/* Ipopt's max_iter counts iterations, each of which may take many evaluations (line
 * search, restoration): stop after as many evaluations as NLopt's maxeval allows. */
static Bool cb_iter(Index alg_mod, Index iter_count, Number obj_value, Number inf_pr, Number inf_du,
                    Number mu, Number d_norm, Number regularization_size, Number alpha_du,
                    Number alpha_pr, Index ls_trials, UserDataPtr ud)
{
    (void)alg_mod, (void)iter_count, (void)obj_value, (void)inf_pr, (void)inf_du, (void)mu;
    (void)d_norm, (void)regularization_size, (void)alpha_du, (void)alpha_pr, (void)ls_trials;
    const sz_run *run = ud;
    return run->eval_cap <= 0 || vc_sizing_evaluations(run->s) - run->eval_start < run->eval_cap;
}

vc_status vc_sz_solve_ipopt(sz_run *run, const vc_solve_opts *o, const double *z0)
{
    int n = run->nv, m = run->nc;
    double lo[3], hi[3], gl[VC_SIZING_MAX_CONS], gu[VC_SIZING_MAX_CONS];
    vc_sizing_bounds(run->s, lo, hi);
    for (int i = 0; i < m; i++) {
        gl[i] = -1e19; /* below nlp_lower_bound_inf: no lower bound */
        gu[i] = 0;
    }
    IpoptProblem nlp = CreateIpoptProblem(n, lo, hi, m, gl, gu, n * m, 0, 0, cb_f, cb_g, cb_grad,
                                          cb_jac, cb_h);
    if (!nlp)
        return vc_error_set(run->err, VC_ERR_INTERNAL, NULL, 0, "Ipopt: cannot create the problem");
    AddIpoptIntOption(nlp, (char *)"print_level", o->ipopt_print_level);
    AddIpoptStrOption(nlp, (char *)"sb", (char *)"yes");
    AddIpoptStrOption(nlp, (char *)"hessian_approximation", (char *)"limited-memory");
    AddIpoptNumOption(nlp, (char *)"tol", 1e-10);
    AddIpoptNumOption(nlp, (char *)"constr_viol_tol", 1e-9);
    AddIpoptNumOption(nlp, (char *)"acceptable_tol", 1e-8);
    AddIpoptIntOption(nlp, (char *)"max_iter", o->max_eval > 0 ? o->max_eval : 3000);
    AddIpoptStrOption(nlp, (char *)"mu_strategy", (char *)"adaptive");
    run->eval_start = vc_sizing_evaluations(run->s);
    run->eval_cap = o->max_eval > 0 ? o->max_eval : 5000;
    SetIntermediateCallback(nlp, cb_iter);
    double x[3], obj = 0, mult_g[VC_SIZING_MAX_CONS], g[VC_SIZING_MAX_CONS];
    memcpy(x, z0, (size_t)n * sizeof *x);
    int status = IpoptSolve(nlp, x, g, &obj, mult_g, NULL, NULL, run);
    FreeIpoptProblem(nlp);
    vc_solve_result *r = run->r;
    memcpy(r->z, x, (size_t)n * sizeof *x);
    r->f = obj;
    r->status_code = status;
    snprintf(r->status_msg, sizeof r->status_msg, "Ipopt: %s (%d)", status_text(status), status);
    /* Ipopt's ApplicationReturnStatus as outcomes: 0, 1 converged; 5 (our
     * evaluation cap, cb_iter), -1 (max_iter), -4 (CPU time) the cap; 2 infeasible;
     * every other code stalled (vc_sizing_solve's KKT check decides) */
    r->outcome = status == 0 || status == 1 ? VC_SOLVE_CONVERGED
               : status == 5 || status == -1 || status == -4 ? VC_SOLVE_CAP
               : status == 2 ? VC_SOLVE_INFEASIBLE : VC_SOLVE_STALLED;
    r->converged = r->outcome == VC_SOLVE_CONVERGED;
    if (run->status != VC_OK)
        return run->status;
    return VC_OK;
}
