/* optim_int.h - internals shared by the sizing problem and its solver adapters. */
#ifndef VC_OPTIM_INT_H
#define VC_OPTIM_INT_H

#include "optim/optim.h"

enum { VC_SIZING_MAX_PROFILES = 8 };

typedef struct {
    char name[64];
    int n;
    double *buf;              /* owns t, F, G, v, dF, dG, sw */
    double *t, *F, *G, *v, *dF, *dG; /* G = a + g */
    double *sw;               /* Kf_ref / Kf(x(t)) per sample (1: Kf constant; vc_sizing_set_kf_along) */
    double IFF, IFG, IGG, T;  /* integrals of sw^2 F^2, sw^2 F G, sw^2 G^2; duration */
    double weight;
} sz_profile;

typedef enum {
    SZ_WIDTH, SZ_MASS, SZ_JPEAK, SZ_JRMS, SZ_VPEAK, SZ_IPEAK, SZ_EPI, SZ_UNDERHANG, SZ_MAGNET_MASS,
    SZ_RADIAL, SZ_HEIGHT, /* round: the winding in the gap, the coil above the cup's bottom */
    SZ_KF_STROKE          /* min Kf(x) / max Kf(x) over the travel >= lim.kf_stroke_min */
} sz_con_kind;

struct vc_sizing {
    vc_actuator_params p;     /* with continuous turns */
    vc_sizing_limits lim;
    int np;
    sz_profile prof[VC_SIZING_MAX_PROFILES];
    int nv, nc;
    int con_kind[VC_SIZING_MAX_CONS], con_prof[VC_SIZING_MAX_CONS];
    char con_name[VC_SIZING_MAX_CONS][96];
    double l_hi_eff, h_hi_eff; /* effective upper bounds (m) */
    double E_scale;
    long evals;
    double stroke_m;          /* the stroke the underhung layout uses */
    double stroke_v_m;        /* the profiles' largest |int v dt| (without lim.stroke_m) */
    int have_corr;
    vc_kf_correction corr;
    int have_box;
    double box_lo[3], box_hi[3]; /* trust region (mm), intersected with the bounds */
    int round;                /* 1: the round coil (vc_sizing_new_round), variables height, depth */
    vc_design d;              /* round: the design the winding and circuit read */
};

/* A solver run's bookkeeping: the last evaluation cached (Ipopt asks for f, grad,
 * g and the Jacobian at the same point separately), the best feasible objective
 * history, and the first evaluation error. */
typedef struct {
    vc_sizing *s;
    int nv, nc;
    double z[3], f, grad[3], c[VC_SIZING_MAX_CONS], jac[VC_SIZING_MAX_CONS * 3];
    int have;
    double best;              /* best feasible objective so far (J) */
    vc_solve_result *r;
    vc_status status;
    vc_error *err;
    double penalty;           /* > 0: NLopt's CRS2 stage minimises f + penalty * sum max(0, c)^2 */
    long eval_start, eval_cap; /* Ipopt: stop after eval_cap evaluations (as NLopt's maxeval) */
    void *nlopt;              /* the running NLopt stage: stopped at an evaluation error */
} sz_run;

/* Evaluate at z (cached); 0 on success, -1 after an evaluation error. */
int vc_sz_run_eval(sz_run *run, const double *z);

vc_status vc_sz_solve_ipopt(sz_run *run, const vc_solve_opts *o, const double *z0);
vc_status vc_sz_solve_nlopt(sz_run *run, const vc_solve_opts *o, const double *z0);
/* The outcome of NLopt's local stage ending with code `code` (an nlopt_result); for
 * codes that are solver errors, VC_OK is not returned: *st gets the status. Exposed
 * for tests. */
vc_solve_outcome vc_sz_nlopt_outcome(int code, vc_status *st);

#endif
