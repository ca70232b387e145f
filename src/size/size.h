/* size.h - the sizing (docs/sizing.md): the presizing of paper 2.5.1 with the turns and
 * wire of 2.6 (vc_size, below; size.c, size_write.c), and the FEM in the loop (size_fem.c).
 *
 * Presizing with the FEM in the loop (issue 11): E_j minimised over
 * (h_b, l_b) with Kf from the FEM instead of eq. 6-7, the iron thickness chosen
 * against a field-loss limit, and the figures that show the optimum holds.
 *
 * Method (docs/sizing.md): a trust-region model-management loop on the analytic
 * sizing problem (optim.h). At each iterate x_k the FEM gives the ratio
 * c = Kf_fem / Kf_eq7 and its gradient (central differences, each point re-meshed
 * and re-solved); the sizing problem with Kf_eq7 (c_k + g_k . (x - x_k)) is then a
 * first-order consistent surrogate of the FEM model, minimised with the exact-
 * gradient solver inside a box of radius Delta around x_k; the step is accepted
 * by the ratio of the FEM's actual to the surrogate's predicted decrease of a
 * merit (E_j plus an exact penalty on the largest violation), and
 * Delta adapts (Alexandrov, Dennis, Lewis, Torczon, Struct. Optim. 15 (1998)
 * 16-23; Conn, Gould, Toint, Trust-Region Methods, SIAM 2000, ch. 6). It stops
 * when the KKT residual with the FEM gradients is below the tolerance, so the
 * result is first-order optimal for the FEM model, not a fixed point of a
 * constant correction factor.
 *
 * Kf at the centre is the magnets-only quarter model, 2 N l <Bx> over the upper
 * bundle; Kf over the profiles' travel is the half model with the coil displaced, at
 * the design current density, on a grid of fem opts' stroke_points with Steffen's
 * interpolant. The objective is the energy of the real motion, E_j = sum over the
 * profiles of int R (F - m (a + g))^2 / Kf(x(t))^2 dt (eq. 8 with Kf at each sample's
 * position); the grid's change with (h_b, l_b) enters the correction c through the
 * ratio of E_j on the iterate's grid to E_j on the point's own (c_effective), so the
 * surrogate stays first-order consistent. limits.kf_stroke_min is a row on the grid's
 * min / max with its FEM gradient.
 *
 * Wire and turns are decisions (docs/sizing.md, "Wire and turns"): each wire of the
 * table fills pi/4 (d / d_overall)^2 wire.space_factor of the bundle with copper; the
 * analytic optimum of every wire picks the loop's first, the surrogate at the FEM
 * optimum re-checks every wire (a better one re-runs the loop), then whole turns: the
 * two integers next to the continuous N, each in its best bundle, solved by the FEM.
 *
 * Round designs (actuator.kind = round, docs/round.md "Sizing"): the same loop on
 * vc_sizing_new_round with c = (Bl/N)_FEM / (Bl/N)_circuit from vc_fem_round_solve
 * (variables: the winding's height and depth); no iron choice, stroke figures or wire.
 *
 * Life cycle: vc_size_fem_new (design, profiles) -> vc_size_fem_run -> result;
 * vc_size_fem_eval re-solves any (h_b, l_b) by the FEM; vc_size_fem_free. */
#ifndef VC_SIZE_H
#define VC_SIZE_H

#include "core/design.h"
#include "core/error.h"
#include "core/sweep.h"
#include "device/device.h"
#include "fem/fem.h"
#include "optim/optim.h"
#include "profiles/profiles.h"

/* The closed loop's peak current (A) of design d (every sized value explicit, as
 * vc_size_fem_apply writes it) on each of the n profiles, with its plant's Kf(x) at the
 * nk positions x_m (the profiles' convention, from rest, down positive) given relative
 * to Kf at rest (kf_rel, 1 at x = 0): the transient check's loop, which sits beside the
 * sizing (src/control, vc_ctl_size_loop) and so is handed in. */
typedef vc_status (*vc_size_loop_fn)(const vc_design *d, const double *x_m, const double *kf_rel, int nk,
                                     const vc_profile *const *prof, int n, double *i_peak_A, void *user,
                                     vc_error *err);

typedef struct {
    vc_solver_kind solver;   /* the surrogate's solver (Ipopt by default; NLopt's local stage) */
    double size_scale;       /* multiplies the design's fem.size_scale (tests: 2, a reduced mesh) */
    int max_iter;            /* cap on trust-region iterations (30) */
    double kkt_tol;          /* stop at this FEM-gradient KKT residual (2e-3) */
    double fd_step;          /* central-difference step relative to each variable (1e-2) */
    double noise_rel;        /* E_j's re-meshing noise, relative (3e-5): a rejected step
                                predicting less than this ends the loop */
    double delta0;           /* initial trust radius relative to each variable (0.1) */
    int stroke_points;       /* positions for Kf(x) over the profiles' range (7; 0: none) */
    int ideal_iron;          /* 1: iron linear with mu_r 1e5 (the circuit's ideal iron) */
    const char *iron_path;   /* B-H CSV; NULL: data/materials/<iron.material>.csv or the path */
    const char *wire_path;   /* wire table; NULL: data/wires/<wire.table>.csv or the path */
    double start_h_m, start_l_m; /* > 0: the analytic optimum, already solved by the caller
                                    (round: the app's two-start solve); 0: solved here */
    vc_log_fn log;           /* progress (may be NULL) */
    void *log_user;
    vc_size_loop_fn loop;    /* the loop's response for the current row (NULL: the open
                                loop's F_act / Kf(x) alone; docs/sizing.md "The loop's current") */
    void *loop_user;
} vc_size_fem_opts;
void vc_size_fem_opts_default(vc_size_fem_opts *o);

enum { VC_SIZE_FEM_MAX_STROKE = 33 };

/* One point re-solved by the FEM. */
typedef struct {
    double h_b_m, l_b_m;
    double kf_ratio;           /* c = Kf_fem / Kf_eq7 at the centre, Kf_fem along the key */
    double end_factor;         /* of it, the end effect along the key (Kf / Kf_planar) */
    double B_gap_mean_T;       /* FEM, mean Bx over the upper bundle */
    vc_sizing_point pt;        /* figures with the FEM's centre Kf (pt.act.Kf_N_per_A) */
    double max_violation;      /* largest scaled constraint (> 0: infeasible) */
} vc_size_fem_point;

typedef struct {
    /* the FEM optimum */
    vc_size_fem_point fem;
    double dc_dh_per_m, dc_dl_per_m; /* FEM gradient of c there */
    double kkt_residual;       /* with the FEM gradients, scaled as vc_sizing_kkt */
    double lambda[VC_SIZING_MAX_CONS]; /* multipliers of the surrogate at the optimum */
    int converged;             /* 1: KKT residual below the tolerance and feasible */
    int iterations, accepted;  /* trust-region iterations, accepted steps */
    long fem_solves;           /* every FEM solve (gradients, candidates, stroke, iron) */
    double fem_s, time_s;      /* FEM wall time, whole run wall time */
    double cpu_s;              /* whole run, process CPU time (robust on a shared machine) */
    char status[160];          /* how the loop ended */
    /* the analytic optimum and how far the FEM one moved */
    vc_sizing_point analytic;  /* eq. 7 Kf */
    double E_fem_at_analytic_J;/* the FEM's E_j at the analytic optimum */
    double kf_ratio_analytic;
    double moved_h_b_rel, moved_l_b_rel; /* (FEM - analytic) / analytic */
    /* geometry that follows the variables */
    double D_m, magnet_height_m, window_m, iron_thickness_m, iron_height_m;
    double stroke_m;           /* the profiles' largest |x| */
    /* the written design: the wire in use with whole turns, h_b l_b = N d_overall^2 /
       wire.space_factor next to the continuous optimum; pt with Kf along the travel */
    vc_size_fem_point written;
    /* its E_j with Kf(x) along each profile's x(t): the objective, the figure reported */
    double E_j_stroke_J[8], E_stroke_total_J;
    double E_centre_J[8], E_centre_total_J; /* the same design with the centre Kf alone */
    int n_stroke;              /* the grid of Kf(x) over the profiles' travel */
    double stroke_x_m[VC_SIZE_FEM_MAX_STROKE], stroke_kf_ratio[VC_SIZE_FEM_MAX_STROKE];
    double kf_stroke_min_ratio;/* smallest Kf(x) / Kf(0) over the profiles' range */
    double kf_stroke_rel_min;  /* smallest Kf(x) / largest Kf(x) over it (limits.kf_stroke_min) */
    double x_bl_m;             /* X_Bl: from rest to where Kf is 0.82 of its largest (NAN: beyond
                                  the travel) */
    int wires_tried, wire_rounds; /* wire problems solved; loops re-run for a better wire */
    /* iron as a decision (limits.iron_field_loss_max) */
    int iron_chosen;
    double iron_field_ratio;   /* B_gap_mean / ideal iron's at the same geometry */
    double iron_mass_kg;       /* the two walls of one actuator */
    double magnet_mass_kg;
    /* the written design's wire and turns (a decision: optim.h figures with Kf(x)) */
    int wire_ok;               /* 1: within the drive and every limit; 0: best found */
    vc_wire_choice wire;
    double E_j_wire_J[8];      /* = E_j_stroke_J: what the written design gives */
    /* the current row with the loop's response (opts.loop): the row holds loop_factor x
       the open loop's largest F_act / Kf(x) within the limit, loop_factor the closed loop's
       largest peak over the open loop's at the last design the loop ran on */
    int loop_rounds;           /* closed-loop runs (0: no loop given; loop_factor 1) */
    double loop_factor;
    double i_peak_open_A;      /* the written design's largest F_act / Kf(x) (= wire.I_peak_A) */
    double i_peak_loop_A;      /* the sizing's prediction: loop_factor x i_peak_open_A */
    double i_peak_closed_A;    /* the closed loop's largest peak on the written design */
} vc_size_fem_result;

typedef struct vc_size_fem vc_size_fem;

/* The profiles are borrowed until vc_size_fem_free; names label them. Weights
 * from optim.weights when optim.objective = weighted (else 1). */
vc_status vc_size_fem_new(const vc_design *d, const vc_profile *const *profiles,
                          const char *const *names, int n_profiles, const vc_size_fem_opts *o,
                          vc_size_fem **out, vc_error *err);
void vc_size_fem_free(vc_size_fem **sf);

/* The analytic optimum, then the trust-region loop from it, the iron choice when
 * limits.iron_field_loss_max is set, and the stroke figures. */
vc_status vc_size_fem_run(vc_size_fem *sf, vc_size_fem_result *r, vc_error *err);

/* One FEM solve at (h_b, l_b) with the current iron: c, E_j and feasibility
 * (leaves the sizing problem corrected by that point's constant c). */
vc_status vc_size_fem_eval(vc_size_fem *sf, double h_b_m, double l_b_m, vc_size_fem_point *pt,
                           vc_error *err);
/* Kf(x) / Kf at the field's centre, both along the key (the plant's,
 * vc_fem_kf_along_key), at coil displacements x_m[0..n) from rest (profile convention,
 * down positive; half model, design current density, each position meshed). */
vc_status vc_size_fem_stroke(vc_size_fem *sf, double h_b_m, double l_b_m, const double *x_m, int n,
                             double *ratio, vc_error *err);
/* Write the sized values into d (in memory, every one explicit): coil.height,
 * coil.thickness, coil.window, coil.wire_diameter, coil.turns, magnet.thickness,
 * magnet.height, iron.thickness, iron.height. The rest of d is left as it is. */
void vc_size_fem_apply(const vc_size_fem_result *r, vc_design *d);

/* The ideal iron the iron limit compares with: linear, mu_r 1e5 up to 10 T (the
 * circuit model's iron). *out owned by the caller (vc_fem_bh_free). */
vc_status vc_size_fem_ideal_iron(vc_fem_bh **out, vc_error *err);

/* Round (size.c): lim->round_L0_H and round_L0_turns from one FEM solve at the design
 * with the coil at rest, rest_m from the field's centre (its Le and whole turns) when
 * limits.voltage_peak_max is set; else lim is left as it is. */
vc_status vc_size_round_inductance(const vc_design *d, double rest_m, vc_sizing_limits *lim,
                                   vc_error *err);

/* Evaluate (vc_size_fem_eval) with wire d_m of the design's table wound at
 * wire.space_factor, the drive's limits as constraints: the problem vc_size_fem_run
 * solves for that wire (VC_ERR_INPUT: not in the table). *index: its row (may be NULL);
 * *n_wires: the table's length (may be NULL). */
vc_status vc_size_fem_use_wire(vc_size_fem *sf, double d_m, int *index, int *n_wires, vc_error *err);
/* The table's row k (0 <= k < n_wires): bare and overall diameter. */
void vc_size_fem_wire(const vc_size_fem *sf, int k, double *d_m, double *d_overall_m);

/* The sizing problem it corrects (constraint names, bounds, the analytic model). */
vc_sizing *vc_size_fem_sizing(vc_size_fem *sf);
long vc_size_fem_solves(const vc_size_fem *sf);

/* ---- the presizing of paper 2.5.1 (Table 1), turns and wire of 2.6 (size.c, size_write.c) ---- */

enum { VC_SIZE_MAX_PROFILES = 8, VC_SIZE_MAX_RUNS = VC_SIZE_MAX_PROFILES + 1 };

typedef struct {
    int optimizer;              /* 0 nlopt, 1 ipopt, 2 both */
    int field_set;              /* 1: field below; 0: the design's optim.field */
    vc_field field;             /* fem: the FEM in the loop after the analytic sizing */
    vc_log_fn log;              /* the FEM loop's progress (may be NULL) */
    void *log_user;
    vc_size_loop_fn loop;       /* the FEM sizing's current row: the loop's response (may be NULL) */
    void *loop_user;
} vc_size_opts;

/* The profiles of one sizing. */
typedef struct {
    vc_profile *prof[VC_SIZE_MAX_PROFILES];
    char names[VC_SIZE_MAX_PROFILES][128];
    int np;
    vc_sizing_profile sp[VC_SIZE_MAX_PROFILES];
} vc_size_session;

/* One optimum: the solver's result, the point, and the actuator with the design's wire
 * and whole turns. */
typedef struct {
    vc_solve_result r;
    vc_sizing_point pt;
    vc_actuator act_n;
    int ok; /* this solver ran */
} vc_size_optimum;

/* One problem: a profile alone, or all of them together (combined). */
typedef struct {
    vc_sizing *s;
    int combined;
    const char *name;           /* the profile's name, or "all" */
    vc_size_optimum opt[2]; /* [0] Ipopt, [1] NLopt */
} vc_size_run;

typedef struct {
    vc_size_session ss;
    vc_actuator_params p;
    vc_sizing_limits lim;
    double width_m;
    int n_runs;                 /* problems solved */
    vc_size_run run[VC_SIZE_MAX_RUNS];
    int infeasible;             /* the limits cannot all be met: why */
    char why[1024];
    int complete;               /* every problem solved and the wire chosen */
    const vc_size_optimum *best; /* the final problem's optimum (Ipopt's if it ran) */
    double V_max_V, I_max_A;    /* the drive limits the wire choice keeps */
    int have_wire;
    vc_wire_choice wire;        /* turns and wire at the optimum */
    char wire_warning[800];     /* no wire keeps the limits: the closest ("" if fine) */
    int have_design_coil;       /* coil.turns set: the design's own coil checked */
    vc_wire_choice design_coil;
    double coil_h_m, coil_l_m, coil_wire_d_m;
    int coil_turns;
    vc_field field;             /* the sizing's Kf */
    vc_size_fem_result *fem;    /* field fem: the FEM optimum (malloc'd; NULL otherwise) */
    int fem_failed;             /* the FEM loop ended infeasible or unconverged: fem->status */
    int round;                  /* actuator.kind = round: the round sizing (height, depth) */
    char written[1100];         /* the sized design written ("" none) */
    vc_design sized;            /* complete: the design it sized (vc_size_sized) */
    int have_sized;
} vc_size_result;

/* The sizing of df against r->ss, the profiles the caller loaded into a zeroed r (the
 * session is r's from then on: vc_size_free frees it). VC_OK also when infeasible
 * (r->infeasible); a failure leaves the problems solved so far in r for the text. */
vc_status vc_size(const vc_design_file *df, const vc_size_opts *o, vc_size_result *r, vc_error *err);
/* The design it sized: d with coil.height and coil.thickness at the final optimum and
 * coil.turns and coil.wire_diameter of the wire choice (r complete, else VC_ERR_CHECK). */
vc_status vc_size_design(const vc_design *d, const vc_size_result *r, vc_design *out,
                         vc_error *err);
/* The design a sizing produced with every sized value explicit: the FEM optimum's
 * (vc_size_fem_apply) when field fem ran, else the analytic one's h_b, l_b, wire,
 * turns, magnet thickness, magnet height, window and iron height. */
vc_status vc_size_sized(const vc_design *d, const vc_size_result *r, vc_design *out,
                        vc_error *err);
/* Write `path`: df's file with each sized key (and each --set override) edited in
 * place by vc_design_edit_ini, a comment on every changed line naming its origin and
 * the old value; atomic, and never df's own file (VC_ERR_INPUT). */
vc_status vc_size_write(const vc_design_file *df, vc_size_result *r, const char *path,
                        vc_error *err);
void vc_size_free(vc_size_result *r);
void vc_size_session_free(vc_size_session *ss);

/* The pieces the sweep and the Pareto front reuse. */
/* One problem with the chosen solvers (0 nlopt, 1 ipopt, 2 both): opt[0] Ipopt, opt[1] NLopt. */
vc_status vc_size_solve(vc_sizing *s, const vc_design *d, int which, vc_size_optimum opt[2],
                        vc_error *err);
void vc_size_optimum_clear(vc_size_optimum opt[2]);
/* Ipopt's optimum if it ran, else NLopt's. */
const vc_size_optimum *vc_size_first_ok(const vc_size_optimum opt[2]);
/* The FEM in the loop on ss's profiles into out (start: the analytic optimum already
 * solved, round; NULL: solved there). */
vc_status vc_size_fem_session(const vc_design *d, const vc_size_session *ss, const vc_size_opts *o,
                              const vc_sizing_point *start, vc_size_fem_result *out, vc_error *err);

/* ---- the figures of `vcoil size` (size_plot.c) ---- */
/* E_j over s's (h_b, l_b) box as a PNG at path: log10 E_j over the feasible coils (the
 * mass limit lim->mass_max_kg and the key's width blank the rest), the limits red, the
 * optima marked (opt[0] Ipopt a cross, opt[1] NLopt a plus, fem_opt a square; NULL: none). */
vc_status vc_size_plot_map(const char *path, const vc_sizing *s, const vc_actuator_params *p,
                           const vc_sizing_limits *lim, const vc_size_optimum opt[2],
                           const vc_sizing_point *fem_opt, vc_error *err);
/* The convergence of both solvers as a PNG at path: the best feasible E_j's relative gap
 * to the better final optimum over the objective evaluations (nothing when neither ran). */
vc_status vc_size_plot_history(const char *path, const vc_size_optimum opt[2], vc_error *err);

/* ---- size --sweep and --pareto (size_sweep.c, docs/sizing.md) ---- */

enum { VC_SIZE_SWEEP_COLS = 8, VC_SIZE_SWEEP_FEM_COLS = 8 };

/* Re-sized for each value of a design key. */
typedef struct {
    int n;        /* points sized */
    double *rows; /* n x VC_SIZE_SWEEP_COLS: value_si, h_b_m, l_b_m, D_m, E_j_J, mass_kg,
                     solver_relative_difference, converged */
    double *fem;  /* field fem (else NULL): n x VC_SIZE_SWEEP_FEM_COLS: h_b_m, l_b_m, E_j_J
                     (centre Kf), E_j_stroke_J (Kf(x)), kf_ratio, kkt_residual, fem_solves,
                     converged */
} vc_size_sweep_result;

/* The profiles of a sizing into ss (the caller's zeroed session; vc_size_session_free):
 * the n_specs paths or built-in kinds (vc_device_get_profile), else the design's
 * optim.profiles against its folder; weights from optim.weights when optim.objective =
 * weighted (else 1). */
vc_status vc_size_profiles(vc_size_session *ss, const vc_design_file *df, const char *const *specs,
                           int n_specs, vc_error *err);

/* The combined problem's optimum for each value of sw (df varied in memory through
 * vc_design_set_value, set_index the override's position) on the profiles of
 * vc_size_profiles (loaded once, after the first value is set), and the FEM in the loop
 * after it when the field is fem; the table to csv and its figure to plot (NULL: none).
 * Refused for a kind without it (device.h). */
vc_status vc_size_sweep(vc_design_file *df, const vc_size_opts *o, const char *const *profiles,
                        int n_profiles, const vc_sweep *sw, int set_index, const char *csv,
                        const char *plot, vc_size_sweep_result *r, vc_error *err);
void vc_size_sweep_free(vc_size_sweep_result *r);

/* The epsilon-constraint front of E_j against coil mass (Ipopt) after a sizing r. */
typedef struct {
    double mass_max_kg, mass_kg, h_b_m, l_b_m, E_j_J;
    int ok;              /* 0: infeasible, status says why */
    char status[128];
} vc_size_pareto_point;

typedef struct {
    int n;               /* points tried */
    vc_size_pareto_point *pt;
} vc_size_pareto_result;

/* n mass limits from 0.15 to 1 of the free optimum's mass, each sized on r's profiles
 * and limits; a limit that cannot be met has no row (mass_max_kg -1). The front to csv
 * and its figure to plot (NULL: none). */
vc_status vc_size_pareto(const vc_design *d, const vc_size_result *r, int n, const char *csv,
                         const char *plot, vc_size_pareto_result *pr, vc_error *err);
void vc_size_pareto_free(vc_size_pareto_result *pr);

/* ---- fem --sweep: one planar solve per value of a design key (size_fem_sweep.c) ---- */

enum { VC_SIZE_FEM_SWEEP_COLS = 11 };
/* The iron-thickness root search (docs/fem.md, "Iron thickness"): converged when the
 * bracket is below 0.01 mm (above the mesh's noise in the ratio, ~1e-4 of the field
 * over a slope of ~0.02 per mm near 95 %), at most 40 iterations. */
#define VC_SIZE_IRON_XTOL_M 1e-5
enum { VC_SIZE_IRON_MAX_ITER = 40 };

typedef struct {
    vc_device_fem_req fem;  /* each solve's request (device.h) */
    const vc_sweep *sw;
    int set_index;          /* the override's position after the user's --set ones */
    const char *csv, *plot; /* files to write, NULL: none */
    int jobs;               /* threads for the values (0: every online core; the same
                               bytes for any number) */
} vc_size_fem_sweep_opts;

typedef struct {
    int n;        /* points solved (all of them on success) */
    double *rows; /* n x VC_SIZE_FEM_SWEEP_COLS: value_si, B_gap_mean_T, B_gap_center_T,
                     B_wall_mid_T, B_iron_far_max_T, B_iron_max_T, Kf_N_per_A, L_H,
                     newton_iterations, triangles, iron_mass_kg (the two walls per key) */
    /* a sweep of iron.thickness: the gap field against ideal iron's (one solve with
     * ideal iron at the design's own wall t_ideal_m: ideal iron's field hardly depends
     * on it, and not on the grid) */
    int have_ideal;
    double ratio_target[3];  /* 0.90, 0.95, 0.98 */
    double B_ideal_T, t_ideal_m;
    double t_ratio_m[3];  /* the wall reaching 90 / 95 / 98 % of it: a root search on the
                             FEM bracketed by the sweep's thinnest crossing (NAN: the sweep
                             does not bracket it, ratio_ending says which way) */
    double mass_ratio_kg[3]; /* the iron per key at that wall */
    int ratio_solves[3];     /* FEM solves of each search */
    char ratio_ending[3][120]; /* how each search ended */
} vc_size_fem_sweep_result;

/* df is varied in memory (the swept key is left changed); a sweep of iron.thickness
 * adds the ideal-iron solve and the three walls. */
vc_status vc_size_fem_sweep(vc_design_file *df, const vc_size_fem_sweep_opts *o,
                            vc_size_fem_sweep_result *r, vc_error *err);
void vc_size_fem_sweep_free(vc_size_fem_sweep_result *r);

#endif
