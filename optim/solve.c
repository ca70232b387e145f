/* solve.c - the solver-independent part of a sizing run: evaluation cache,
 * history, timing, and the KKT check that both solvers' answers go through. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/clock.h"
#include "optim/optim_int.h"

const char *vc_solver_kind_str(vc_solver_kind k)
{
    switch (k) {
    case VC_SOLVER_IPOPT: return "ipopt";
    case VC_SOLVER_NLOPT: return "nlopt";
    }
    return "?";
}

const char *vc_solve_outcome_str(vc_solve_outcome o)
{
    switch (o) {
    case VC_SOLVE_CONVERGED: return "converged";
    case VC_SOLVE_CAP: return "evaluation cap reached";
    case VC_SOLVE_STALLED: return "stalled";
    case VC_SOLVE_INFEASIBLE: return "infeasible";
    }
    return "?";
}

void vc_solve_opts_default(vc_solve_opts *o)
{
    memset(o, 0, sizeof *o);
    o->xtol_rel = 1e-10;
    o->max_eval = 5000;
    o->global_max_eval = 3000;
    o->seed = 1;
    o->global = VC_GLOBAL_CRS2;
    o->local = VC_LOCAL_SLSQP;
}

void vc_solve_result_clear(vc_solve_result *r)
{
    free(r->hist_f);
    memset(r, 0, sizeof *r);
}

int vc_sz_run_eval(sz_run *run, const double *z)
{
    if (run->have && memcmp(run->z, z, (size_t)run->nv * sizeof *z) == 0)
        return 0;
    vc_status st = vc_sizing_eval(run->s, z, &run->f, run->grad, run->c, run->jac, run->err);
    if (st != VC_OK) {
        if (run->status == VC_OK)
            run->status = st;
        run->have = 0;
        return -1;
    }
    memcpy(run->z, z, (size_t)run->nv * sizeof *z);
    run->have = 1;
    double viol = 0;
    for (int i = 0; i < run->nc; i++)
        viol = fmax(viol, run->c[i]);
    /* physical objective for the history: the scaled f times the energy scale;
     * with the epigraph form f is t itself, an upper bound that is tight at
     * feasible points */
    double fJ = run->f * vc_sizing_E_scale(run->s);
    if (viol <= 1e-8 && fJ < run->best)
        run->best = fJ;
    vc_solve_result *r = run->r;
    if (r->n_hist < VC_SIZING_MAX_HIST && r->hist_f)
        r->hist_f[r->n_hist++] = isfinite(run->best) ? run->best : (double)NAN;
    return 0;
}

vc_status vc_sizing_solve(vc_sizing *s, vc_solver_kind k, const vc_solve_opts *o,
                          const double *z0, vc_solve_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    r->solver = k;
    r->hist_f = malloc(VC_SIZING_MAX_HIST * sizeof *r->hist_f);
    if (!r->hist_f)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    sz_run run;
    memset(&run, 0, sizeof run);
    run.s = s;
    run.nv = vc_sizing_n_vars(s);
    run.nc = vc_sizing_n_cons(s);
    run.best = INFINITY;
    run.r = r;
    run.err = err;
    vc_sizing_reset_evaluations(s);
    double t0 = vc_clock_s();
    vc_status st = k == VC_SOLVER_IPOPT ? vc_sz_solve_ipopt(&run, o, z0) : vc_sz_solve_nlopt(&run, o, z0);
    r->time_s = vc_clock_s() - t0;
    r->evaluations = vc_sizing_evaluations(s);
    if (st == VC_OK)
        st = run.status;
    if (st == VC_OK)
        st = vc_sizing_kkt(s, r->z, r, err);
    if (st != VC_OK) {
        /* a failed solve owns nothing: callers clear only results they use */
        free(r->hist_f);
        r->hist_f = NULL;
        r->n_hist = 0;
        return st;
    }
    vc_sizing_eval(s, r->z, &r->f, NULL, NULL, NULL, err);
    s->evals--;
    /* A reported success must also be feasible; a stall at a point that passes the
     * KKT check is an optimum all the same (first-order conditions, Nocedal & Wright
     * thm 12.1); a capped run stays capped, whatever its point. */
    int feasible = r->max_violation <= 1e-6;
    if (r->outcome == VC_SOLVE_STALLED && feasible && r->kkt_residual <= VC_SOLVE_KKT_ACCEPT)
        r->outcome = VC_SOLVE_CONVERGED;
    if (!feasible && r->outcome != VC_SOLVE_CAP)
        r->outcome = VC_SOLVE_INFEASIBLE;
    r->converged = r->outcome == VC_SOLVE_CONVERGED;
    return VC_OK;
}
