/* solver_nlopt.c - the NLopt adapter: a global stage (CRS2 on a penalised
 * objective, or ISRES with the constraints; stand-ins for the paper's genetic
 * algorithm), then a local gradient method (SLSQP or MMA) from its best point. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <nlopt.h>

#include "optim/optim_int.h"

/* An evaluation error ends the stage at once (NLOPT_FORCED_STOP); the error itself
 * is on run->status. */
static void stop(sz_run *run)
{
    if (run->nlopt)
        nlopt_force_stop((nlopt_opt)run->nlopt);
}

static double obj_cb(unsigned n, const double *x, double *grad, void *data)
{
    sz_run *run = data;
    if (vc_sz_run_eval(run, x) != 0) {
        stop(run);
        return HUGE_VAL;
    }
    double f = run->f;
    if (grad)
        memcpy(grad, run->grad, n * sizeof *grad);
    if (run->penalty > 0) { /* derivative-free global stage: no gradient asked */
        for (int i = 0; i < run->nc; i++)
            if (run->c[i] > 0)
                f += run->penalty * run->c[i] * run->c[i];
    }
    return f;
}

static void con_cb(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data)
{
    sz_run *run = data;
    if (vc_sz_run_eval(run, x) != 0) {
        for (unsigned i = 0; i < m; i++)
            result[i] = HUGE_VAL;
        stop(run);
        return;
    }
    memcpy(result, run->c, m * sizeof *result);
    if (grad)
        memcpy(grad, run->jac, (size_t)m * n * sizeof *grad);
}

static const char *result_text(nlopt_result r)
{
    switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol reached";
    case NLOPT_XTOL_REACHED: return "xtol reached";
    case NLOPT_MAXEVAL_REACHED: return "maxeval reached";
    case NLOPT_MAXTIME_REACHED: return "maxtime reached";
    case NLOPT_FAILURE: return "generic failure";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_FORCED_STOP: return "forced stop";
    default: return "?";
    }
}

/* Every nlopt_result of the local stage (NLopt reference, "Return values"):
 *   SUCCESS, STOPVAL_REACHED, FTOL_REACHED, XTOL_REACHED  -> converged (its test met)
 *   MAXEVAL_REACHED, MAXTIME_REACHED                      -> cap: not converged, exit 3
 *   ROUNDOFF_LIMITED ("typically a useful result"),
 *   FAILURE (SLSQP: incompatible linearised constraints,
 *            a singular subproblem)                       -> stalled: converged only if
 *                                                            the KKT check passes
 *                                                            (vc_sizing_solve), else exit
 *                                                            3, or 4 when infeasible
 *   FORCED_STOP (only our stop() at an evaluation error)  -> that evaluation's error
 *                                                            (VC_ERR_NUMERIC without one)
 *   OUT_OF_MEMORY                                         -> VC_ERR_NOMEM
 *   INVALID_ARGS, any other code                          -> VC_ERR_INTERNAL (our bug) */
vc_solve_outcome vc_sz_nlopt_outcome(int code, vc_status *st)
{
    *st = VC_OK;
    switch ((nlopt_result)code) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED: return VC_SOLVE_CONVERGED;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED: return VC_SOLVE_CAP;
    case NLOPT_ROUNDOFF_LIMITED:
    case NLOPT_FAILURE: return VC_SOLVE_STALLED;
    case NLOPT_FORCED_STOP: *st = VC_ERR_NUMERIC; return VC_SOLVE_STALLED;
    case NLOPT_OUT_OF_MEMORY: *st = VC_ERR_NOMEM; return VC_SOLVE_STALLED;
    case NLOPT_INVALID_ARGS:
    default: *st = VC_ERR_INTERNAL; return VC_SOLVE_STALLED;
    }
}

vc_status vc_sz_solve_nlopt(sz_run *run, const vc_solve_opts *o, const double *z0)
{
    unsigned n = (unsigned)run->nv, m = (unsigned)run->nc;
    double lo[3], hi[3], x[3], f = 0;
    vc_sizing_bounds(run->s, lo, hi);
    memcpy(x, z0, n * sizeof *x);
    double tol[VC_SIZING_MAX_CONS];
    for (unsigned i = 0; i < m; i++)
        tol[i] = 1e-10;
    vc_solve_result *r = run->r;
    if (!o->skip_global) {
        nlopt_algorithm ga = o->global == VC_GLOBAL_ISRES ? NLOPT_GN_ISRES : NLOPT_GN_CRS2_LM;
        nlopt_opt g = nlopt_create(ga, n);
        if (!g)
            return vc_error_set(run->err, VC_ERR_NOMEM, NULL, 0, "NLopt: cannot create the global stage");
        nlopt_srand(o->seed); /* reproducible runs */
        nlopt_set_lower_bounds(g, lo);
        /* the epigraph variable needs a finite box for a global search */
        if (n == 3) {
            double hi3[3] = {hi[0], hi[1], 10.0};
            nlopt_set_upper_bounds(g, hi3);
        } else {
            nlopt_set_upper_bounds(g, hi);
        }
        if (ga == NLOPT_GN_ISRES) {
            nlopt_add_inequality_mconstraint(g, m, con_cb, run, tol);
            run->penalty = 0;
        } else {
            run->penalty = 1e3; /* CRS2 takes no constraints: quadratic penalty */
        }
        nlopt_set_min_objective(g, obj_cb, run);
        nlopt_set_maxeval(g, o->global_max_eval > 0 ? o->global_max_eval : 3000);
        nlopt_set_xtol_rel(g, 1e-6);
        run->nlopt = g;
        nlopt_result gr = nlopt_optimize(g, x, &f);
        run->nlopt = NULL;
        nlopt_destroy(g);
        run->penalty = 0;
        /* the global stage only finds a start for the local one: its cap is its
         * budget and a roundoff-limited or failed end still leaves its best point;
         * only the errors of the local stage's table are errors here too */
        vc_status gs = VC_OK;
        if (gr != NLOPT_FAILURE && gr != NLOPT_ROUNDOFF_LIMITED)
            vc_sz_nlopt_outcome(gr, &gs);
        if (run->status != VC_OK)
            return run->status;
        if (gs != VC_OK)
            return vc_error_set(run->err, gs, NULL, 0, "NLopt global stage failed: %s (%d)",
                                result_text(gr), (int)gr);
        r->global_evaluations = vc_sizing_evaluations(run->s);
        if (n == 3) { /* restart the epigraph variable at the worst profile's energy */
            double z[3];
            vc_sizing_start(run->s, x[0] * 1e-3, x[1] * 1e-3, z);
            x[2] = z[2];
        }
    }
    if (run->status != VC_OK)
        return run->status;
    nlopt_algorithm la = o->local == VC_LOCAL_MMA ? NLOPT_LD_MMA : NLOPT_LD_SLSQP;
    nlopt_opt l = nlopt_create(la, n);
    if (!l)
        return vc_error_set(run->err, VC_ERR_NOMEM, NULL, 0, "NLopt: cannot create the local stage");
    nlopt_set_lower_bounds(l, lo);
    nlopt_set_upper_bounds(l, hi);
    nlopt_add_inequality_mconstraint(l, m, con_cb, run, tol);
    nlopt_set_min_objective(l, obj_cb, run);
    nlopt_set_xtol_rel(l, o->xtol_rel > 0 ? o->xtol_rel : 1e-10);
    nlopt_set_ftol_rel(l, 1e-15);
    nlopt_set_maxeval(l, o->max_eval > 0 ? o->max_eval : 5000);
    run->nlopt = l;
    nlopt_result lr = nlopt_optimize(l, x, &f);
    run->nlopt = NULL;
    nlopt_destroy(l);
    memcpy(r->z, x, n * sizeof *x);
    r->f = f;
    r->status_code = (int)lr;
    snprintf(r->status_msg, sizeof r->status_msg, "NLopt %s: %s (%d)",
             la == NLOPT_LD_MMA ? "MMA" : "SLSQP", result_text(lr), (int)lr);
    vc_status st;
    r->outcome = vc_sz_nlopt_outcome(lr, &st);
    r->converged = r->outcome == VC_SOLVE_CONVERGED;
    if (run->status != VC_OK)
        return run->status;
    if (st != VC_OK)
        return vc_error_set(run->err, st, NULL, 0, "%s", r->status_msg);
    return VC_OK;
}
