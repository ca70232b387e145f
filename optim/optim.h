/* optim.h - the presizing problem of paper 2.5.1 (minimum Joule energy over the
 * coil bundle height h_b and thickness l_b) and its solvers, plus the turns and
 * wire choice of paper 2.6.
 *
 * E_j = integral R i^2 dt with i = F_act / Kf and F_act = F - m_coil (a + g)
 * (eq. 8), so for each profile E_j = R/Kf^2 (I_FF - 2 m I_FG + m^2 I_GG) with
 * I_FF = int F^2, I_FG = int F G, I_GG = int G^2 and G = a + g: three integrals
 * computed once, and exact gradients from the actuator model's derivatives.
 * Constraints are written c(x) <= 0, each scaled to order one. */
#ifndef VC_OPTIM_H
#define VC_OPTIM_H

#include "actuator/actuator.h"
#include "core/error.h"

/* A force profile as the sizing needs it (arrays borrowed during vc_sizing_new). */
typedef struct {
    const char *name;
    int n;
    const double *t_s, *F_N, *a_m_per_s2, *v_m_per_s;
    double weight;           /* for VC_OBJ_WEIGHTED */
} vc_sizing_profile;

typedef enum { VC_OBJECTIVE_LIST(VC_CHOICE_ENUM) } vc_objective_kind; /* core/choices.h */
const char *vc_objective_kind_str(vc_objective_kind k);

/* Bounds and limits, SI; a limit of 0 is not imposed. */
typedef struct {
    double h_b_lo, h_b_hi, l_b_lo, l_b_hi;
    double mass_max_kg;
    double magnet_min_m;      /* smallest magnet thickness (width constraint) */
    double h_b_max_m;         /* coil height limit (tightens the bound) */
    double j_peak_max_A_per_m2, j_rms_max_A_per_m2; /* bundle densities N i / (h_b l_b) */
    double V_peak_max_V, I_peak_max_A;              /* with N from the fill factor and wire */
    double g_m_per_s2;        /* gravity term of eq. 8 (+9.81 for the paper's coil) */
    double rate_window_s;     /* window of the di/dt in the voltage: one control period
                                 (0: neighbouring samples) */
    vc_objective_kind objective;
    /* Underhung coil (magnet.overhang set or magnet.height = auto): each bundle
     * centred on its magnet and h_b + 2 stroke + 2 overhang <= h_m (a constraint
     * with fixed magnets, the magnet height itself when auto). */
    int underhung;
    double overhang_m;
    double stroke_m;          /* the coil's largest |x| over the profiles; 0: the largest
                                 |int v dt| from each profile's first sample (profiles
                                 start at rest; callers with positions pass them) */
    double magnet_mass_max_kg; /* four magnets, 4 D h_m l density (0: none) */
    double kf_stroke_min;     /* min Kf(x) / max Kf(x) over the profiles' travel at least this
                                 (0: none); the ratio is the Kf correction's model (below),
                                 1 without one (eq. 6: the field is uniform) */
    /* round only: the coil's L for the voltage row's L di/dt, scaled with the turns as
     * L = L0 (N / N0)^2 (the flux per ampere-turn held at the design's); 0: no L, and a
     * V_peak_max is refused */
    double round_L0_H, round_L0_turns;
} vc_sizing_limits;

/* From a design: bounds, limits and objective (wire/voltage limits only when set). */
void vc_sizing_limits_from_design(const vc_design *d, vc_sizing_limits *lim);

typedef struct vc_sizing vc_sizing;

/* Build the problem. The actuator parameters are copied and switched to
 * continuous turns from the fill factor (N is chosen after the geometry). */
vc_status vc_sizing_new(const vc_actuator_params *p, const vc_sizing_profile *profiles,
                        int n_profiles, const vc_sizing_limits *lim, vc_sizing **out,
                        vc_error *err);
void vc_sizing_free(vc_sizing **s);

/* The round coil's sizing (docs/round.md, "Sizing"): the same problem over the winding's
 * height (variable 0, in place of h_b) and depth (variable 1, in place of l_b), with the
 * winding of vc_actuator_round_eval (continuous turns from the fill) and Bl of
 * vc_actuator_round_circuit_eval, both with exact derivatives. Constraints: radial (the
 * winding and its clearance inside the gap to the cup's wall: the outer diameter is the
 * cup's), height (the coil's bottom above the cup's bottom at the stroke's end), mass,
 * and the j and I limits; the voltage row with L from lim->round_L0_H (refused without it). Bounds: height 1 mm .. twice the pole face plus the
 * magnet (and limits.coil_height_max), depth from one wire (and two turns at 1 mm) .. the gap. The design is copied. */
vc_status vc_sizing_new_round(const vc_design *d, const vc_sizing_profile *profiles,
                              int n_profiles, const vc_sizing_limits *lim, vc_sizing **out,
                              vc_error *err);
int vc_sizing_is_round(const vc_sizing *s);

/* The stroke the sizing uses (m): lim->stroke_m, or from the velocities. */
double vc_sizing_stroke(const vc_sizing *s);
/* The actuator parameters the sizing evaluates (continuous turns, the underhung
 * layout): the FEM composition builds its geometry from the same values. */
const vc_actuator_params *vc_sizing_params(const vc_sizing *s);

/* A Kf correction model: Kf(x) = Kf_eq7(x) (c0 + g . (x - x0)) with x = (h_b, l_b)
 * in metres, applied to Kf and the gap field everywhere (E_j, current, voltage
 * and current-density constraints, the physical figures). With c0 and g the
 * value and gradient of a better model's Kf / Kf_eq7 at x0 (e.g. the FEM's),
 * the problem is a first-order consistent surrogate of that model at x0
 * (Alexandrov, Dennis, Lewis, Torczon, Struct. Optim. 15 (1998) 16-23). */
typedef struct {
    double c0, dc_dh_per_m, dc_dl_per_m, h0_m, l0_m;
    /* the stroke row's model: min Kf(x) / max Kf(x) over the travel, r0 + dr . (x - x0)
       (r0 <= 0: none, the ratio is 1) */
    double r0, dr_dh_per_m, dr_dl_per_m;
} vc_kf_correction;
/* Set (copied) or clear (NULL) the correction. */
void vc_sizing_set_kf_correction(vc_sizing *s, const vc_kf_correction *c);
/* Kf along each sample of profile k: E_j, the currents and the voltage take
 * Kf(x(t)) = Kf / sw[i] (sw[i] = Kf_ref / Kf(x(t_i)), e.g. the FEM's centre Kf over its
 * Kf at the sample's position), so E_j = R / Kf^2 int sw^2 F_act^2 dt (eq. 8 with the
 * position's Kf) keeps its three integrals and exact gradients for a fixed sw; NULL: 1. */
vc_status vc_sizing_set_kf_along(vc_sizing *s, int k, const double *sw, vc_error *err);
/* Restrict the variables (scaled units: mm) to [lo, hi] intersected with the
 * bounds, e.g. a trust region; NULL lo clears it. */
void vc_sizing_set_box(vc_sizing *s, const double *lo, const double *hi);

/* Problem size: variables (h_b, l_b in mm; plus t for the max objective) and constraints. */
int vc_sizing_n_vars(const vc_sizing *s);
int vc_sizing_n_cons(const vc_sizing *s);
const char *vc_sizing_con_name(const vc_sizing *s, int i);
/* Variable bounds and a starting point (the design's coil, clipped). */
void vc_sizing_bounds(const vc_sizing *s, double *lo, double *hi);
void vc_sizing_start(const vc_sizing *s, double h_b_m, double l_b_m, double *z);

/* Scaled objective and constraints with gradients (any output may be NULL);
 * jac is row-major n_cons x n_vars. Counts an evaluation. */
vc_status vc_sizing_eval(vc_sizing *s, const double *z, double *f, double *grad,
                         double *c, double *jac, vc_error *err);
long vc_sizing_evaluations(const vc_sizing *s);
void vc_sizing_reset_evaluations(vc_sizing *s);

/* Physical figures at a point (h_b, l_b in metres). */
typedef struct {
    double h_b_m, l_b_m;
    vc_actuator act;          /* with continuous N */
    double E_j_J[8];          /* per profile (at most 8 profiles) */
    double P_j_mean_W[8];
    double j_peak_A_per_m2[8], j_rms_A_per_m2[8];
    double E_total_J;         /* the objective in joules (sum, max or weighted) */
} vc_sizing_point;
vc_status vc_sizing_point_eval(const vc_sizing *s, double h_b_m, double l_b_m,
                               vc_sizing_point *pt, vc_error *err);
int vc_sizing_n_profiles(const vc_sizing *s);
const char *vc_sizing_profile_name(const vc_sizing *s, int k);
double vc_sizing_E_scale(const vc_sizing *s);   /* joules per unit scaled objective */

/* ---- solvers ---- */
typedef enum { VC_SOLVER_IPOPT = 0, VC_SOLVER_NLOPT = 1 } vc_solver_kind;
const char *vc_solver_kind_str(vc_solver_kind k);
typedef enum { VC_GLOBAL_LIST(VC_CHOICE_ENUM) } vc_global_kind; /* core/choices.h */
typedef enum { VC_LOCAL_LIST(VC_CHOICE_ENUM) } vc_local_kind; /* core/choices.h */

typedef struct {
    double xtol_rel;
    int max_eval;             /* cap per stage */
    int global_max_eval;      /* NLopt global stage */
    unsigned seed;
    vc_global_kind global;
    vc_local_kind local;
    int skip_global;          /* NLopt: local stage only, from the start point */
    int ipopt_print_level;    /* Ipopt's own log on stdout: 0 silent (default), 5 per iteration */
} vc_solve_opts;
void vc_solve_opts_default(vc_solve_opts *o);

enum { VC_SIZING_MAX_CONS = 48, VC_SIZING_MAX_HIST = 20000 };

/* How a solve ended, whichever solver ran: each adapter maps its library's codes here
 * (the tables are in solver_nlopt.c and solver_ipopt.c) and the app maps this to an
 * exit: CONVERGED 0, CAP and STALLED 3 (with the KKT residual), INFEASIBLE 4 (the
 * violated limit). A solver error is a vc_status, not an outcome. */
typedef enum {
    VC_SOLVE_CONVERGED,  /* the solver's own stopping test met, at a feasible point */
    VC_SOLVE_CAP,        /* optim.max_eval (or a time cap) stopped it before its test */
    VC_SOLVE_STALLED,    /* it could make no more progress (roundoff, step too small) and
                            the KKT check does not confirm an optimum */
    VC_SOLVE_INFEASIBLE  /* it ended where a constraint is violated */
} vc_solve_outcome;
const char *vc_solve_outcome_str(vc_solve_outcome o);
/* A stalled solve whose point passes this KKT residual, feasible, is taken as converged
 * (NLopt's roundoff-limited ending "typically returns a useful result"). */
#define VC_SOLVE_KKT_ACCEPT 1e-6

typedef struct {
    vc_solver_kind solver;
    vc_solve_outcome outcome;
    int converged;            /* outcome == VC_SOLVE_CONVERGED */
    int status_code;          /* the library's own code */
    char status_msg[128];
    double z[3];              /* scaled variables */
    double f;                 /* scaled objective */
    double c[VC_SIZING_MAX_CONS];
    double lambda[VC_SIZING_MAX_CONS]; /* multipliers (least squares on the active set) */
    double max_violation;     /* largest c_i > 0 (scaled) */
    double kkt_residual;      /* |grad f + J_A^T lambda| / |grad f| on the active set */
    long evaluations;         /* total */
    long global_evaluations;  /* NLopt global stage */
    double time_s;
    int n_hist;
    double *hist_f;           /* best feasible objective (J) after each evaluation; owned */
} vc_solve_result;

/* Run one solver from z0. The result owns hist_f: vc_solve_result_clear frees it (a
 * failed solve frees it itself and leaves it NULL). */
vc_status vc_sizing_solve(vc_sizing *s, vc_solver_kind k, const vc_solve_opts *o,
                          const double *z0, vc_solve_result *r, vc_error *err);
void vc_solve_result_clear(vc_solve_result *r);
/* Active-set multipliers and KKT residual at z (fills r->c, lambda, kkt_residual,
 * max_violation). Exposed for tests. */
vc_status vc_sizing_kkt(vc_sizing *s, const double *z, vc_solve_result *r, vc_error *err);

/* ---- wires and turns (paper 2.6) ---- */
typedef struct {
    double d_m;               /* bare copper diameter */
    double d_overall_m;       /* grade 1 overall diameter */
} vc_wire;

typedef struct {
    int n;
    vc_wire *w;
    char source[256];
} vc_wire_table;
/* CSV `d_mm,d_overall_mm`. */
vc_status vc_wire_table_load(const char *path, vc_wire_table *t, vc_error *err);
void vc_wire_table_clear(vc_wire_table *t);

/* Drive figures of one (wire, N) for the sizing profiles at the optimum geometry. */
typedef struct {
    double d_m, d_overall_m;
    int N;
    double R_ohm, Kf_N_per_A, L_H, mass_kg;
    double V_peak_V, I_peak_A, j_rms_A_per_m2, j_peak_A_per_m2, P_j_mean_W;
    double margin;            /* min(1 - V/V_max, 1 - I/I_max); >= 0 feasible */
    double space_factor;      /* N d_overall^2 / (h_b l_b): <= ~0.9 winds */
} vc_wire_choice;

/* Figures for a given wire and N at (h_b, l_b); V_max, I_max the drive's. L from
 * the actuator model scaled, or L_per_turn2 (H per turn^2, e.g. from the FEM) when > 0. */
vc_status vc_wire_eval(const vc_sizing *s, double h_b_m, double l_b_m, double d_m,
                       double d_overall_m, int N, double V_max, double I_max,
                       double L_per_turn2, vc_wire_choice *out, vc_error *err);
/* The wire and N of the table with the largest margin, N between fill_min times and
 * all of the turns the fill factor allows (an under-filled bundle raises R/Kf^2, so
 * E_j, by up to 1/fill_min over the geometry's optimum). VC_ERR_CHECK when none is
 * feasible (best returned anyway). */
vc_status vc_wire_choose(const vc_sizing *s, double h_b_m, double l_b_m, const vc_wire_table *t,
                         double V_max, double I_max, double fill_min, vc_wire_choice *best, vc_error *err);

#endif
