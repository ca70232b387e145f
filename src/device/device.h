/* device.h - one device model from the design to the firmware (docs/architecture.md,
 * "Device layer"): a vc_device is built once from a design for its actuator kind
 * (flat, round) behind one interface. It owns the kind's design-to-engine mapping
 * (mesh layout, FEM inputs), an FEM handle that solves again at another position or
 * current, and the plant every stage uses - R(T), Kf (Bl), L, moving mass - each
 * value with its provenance: the analytic model, the FEM, a bench measurement (the
 * fit's record and date), or given in the design. The physics stays in the engines
 * (src/actuator, mesh/, fem/); this layer only chooses and labels. */
#ifndef VC_DEVICE_H
#define VC_DEVICE_H

#include "actuator/actuator.h"
#include "core/design.h"
#include "core/error.h"
#include "fem/fem.h"
#include "mesh/mesh.h"
#include "profiles/profiles.h"

/* Where a plant value comes from. */
typedef enum {
    VC_DEVICE_ANALYTIC, /* the closed-form model (actuator.h): no FEM ran */
    VC_DEVICE_FEM,      /* the design's FEM solve */
    VC_DEVICE_MEASURED, /* a bench fit written by `vcoil fit ... --update` */
    VC_DEVICE_GIVEN     /* a value the design gives ([plant] or [control]) */
} vc_device_source;
/* "analytic", "fem", "measured", "design". */
const char *vc_device_source_str(vc_device_source s);

typedef struct {
    double value;            /* SI */
    vc_device_source source;
    char note[256];          /* what exactly: the FEM quantity, the key, or the fit's
                                record and date (the key's comment in the design file) */
} vc_device_value;

/* An actuator as the coil circuit L di/dt = V - R i - Kf v (paper eq. 4) sees it. */
typedef struct {
    vc_device_value kf_N_per_A; /* Kf (Bl) at rest (coil.rest_offset from the field's centre) */
    vc_device_value l_H;        /* L: the FEM's incremental dpsi/di with the end turns (flat),
                                   the axisymmetric 2 W / I^2 (round: no end turns) */
    vc_device_value r_ohm;      /* R at t_ref_K */
    vc_device_value mass_kg;    /* moving mass */
    double t_ref_K;             /* R's temperature (R(T) = R (1 + alpha (T - t_ref))) */
    double alpha_per_K;         /* copper's temperature coefficient */
    double turns, bundle_area_m2; /* N and the bundle section, for the current density */
    double i_design_A;          /* the current at coil.j_design */
} vc_device_plant;

typedef struct {
    int fem;                 /* 1 (default): Kf and L from the FEM; 0: the analytic model
                                (round: Bl from the disc circuit, no L: plant.l needed) */
    int l_analytic;          /* the analytic L even when the FEM runs (--l-analytic) */
    const char *design_path; /* the design file (NULL: none): a [plant]/[control] value
                                whose comment names a `vcoil fit` record is measured */
    /* The flat kind's FEM at rest with the design current, already solved by the caller
     * on the device's own inputs (vc_device_fem_inputs, vc_device_mesh_geom at rest
     * with vc_device_fem_symmetry, then vc_device_quarter_incremental: what `vcoil run`'s
     * FEM stage solves): its result and its actuator (mesh and engines), which the
     * device takes over (*fem_act is NULL afterwards), so the device does not solve the
     * same inputs again and its Kf and L are that solve's. NULL: the device solves. */
    const vc_fem_actuator_out *fem_out;
    vc_fem_actuator **fem_act;
    /* The round kind's: vc_fem_round_solve at rest with the design current, already
     * solved by the caller (`vcoil run`'s round FEM stage). NULL: the device solves. */
    const vc_fem_round_out *fem_round_out;
} vc_device_opts;
void vc_device_opts_default(vc_device_opts *o);

typedef struct vc_device vc_device;

/* Build the device of design d (copied). VC_ERR_INPUT for a design the kind cannot
 * model, VC_ERR_NUMERIC when its FEM does not converge. */
vc_status vc_device_new(const vc_design *d, const vc_device_opts *o, vc_device **out,
                        vc_error *err);
void vc_device_free(vc_device **dev);

/* "flat" or "round". */
const char *vc_device_kind(const vc_device *dev);
/* The name of actuator.kind `kind` ("flat", "round"; NULL for no kind vcoil models). */
const char *vc_device_kind_name(int kind);
const vc_design *vc_device_design(const vc_device *dev);
/* The design's own actuator: the FEM's Kf and L (analytic where no FEM ran), the
 * model's R and mass. */
const vc_device_plant *vc_device_model(const vc_device *dev);
/* The actuator the checks simulate: the model with the design's [plant] values. */
const vc_device_plant *vc_device_plant_of(const vc_device *dev);
/* What the controller believes (and the firmware header writes): the model with the
 * design's [control] values; its mass is the model's. */
const vc_device_plant *vc_device_control(const vc_device *dev);
/* The design's keys whose values are bench measurements (the comment `fit --update`
 * writes names the record: plant.kf, plant.r, plant.l, plant.mass, control.kf,
 * control.r, control.l, plant.kfx), at most max into keys; returns how many. Only a
 * device built with opts.design_path knows. Measured values belong to the coil that
 * was measured: a re-sized coil must drop them (docs/architecture.md, "Device layer"). */
enum { VC_DEVICE_MAX_MEASURED = 8 };
int vc_device_measured(const vc_device *dev, char (*keys)[16], int max);

/* The analytic model's Kf and L at the design (for comparison; NAN where the kind has
 * none). */
void vc_device_analytic(const vc_device *dev, double *kf_N_per_A, double *l_H);

/* The plant's position convention (docs/fem.md, "Rest position"): every x_m the device
 * takes or gives (vc_device_solve, vc_device_mesh_geom, the Kf(x) tables of the run's
 * stroke, the transient and the firmware) is the coil's displacement from rest, positive
 * as the key goes down (the profiles' x_m); the coil then sits at x_m + offset from the
 * field's centre (the magnets' mid-plane). The one rule of the offset, for the sizing too
 * (its own profiles' travel [lo_m, hi_m], vc_profile_travel): the design's
 * coil.rest_offset, or for auto -(lo_m + hi_m)/2 (the travel centred in the field, for
 * both kinds). */
double vc_device_rest_offset_of(const vc_design *d, double lo_m, double hi_m);
/* The offset of the design's own optim.profiles (vc_device_travel, read only for auto on
 * the flat kind); VC_ERR_IO or VC_ERR_INPUT when a profile cannot be read or parsed. */
vc_status vc_device_rest_offset(const vc_design *d, double *offset_m, vc_error *err);
/* The coil's position from the field's centre (the mesh's, the engines') at the position
 * position_m from rest: position_m + vc_device_rest_offset (the round kind's engines take
 * it, as vc_device_mesh_geom does for the flat one). Errors as vc_device_rest_offset. */
vc_status vc_device_field_position(const vc_design *d, double position_m, double *centre_m,
                                   vc_error *err);
/* coil.rest_offset = auto replaced by its value (vc_device_rest_offset), so a caller that
 * builds many meshes from one design (a stroke, a sweep, a study) reads the profiles
 * once, not at every vc_device_mesh_geom; d unchanged on an error. Not for a design that
 * is sized again (the sizing centres its own profiles' travel). */
vc_status vc_device_resolve_rest_offset(vc_design *d, vc_error *err);
/* The profiles' travel: vc_profile_travel over optim.profiles (from rest; both 0 without
 * a profile). VC_ERR_IO or VC_ERR_INPUT when a profile cannot be read or parsed. */
vc_status vc_device_travel(const vc_design *d, double *lo_m, double *hi_m, vc_error *err);

/* The FEM handle: Kf, L and the force with the coil at x_m from rest carrying i_A
 * (design current when use_design_current), without re-deriving the design (the flat
 * kind re-uses its mesh and CHOLMOD analysis at the rest position). */
typedef struct {
    double x_m, i_A;
    double kf_N_per_A, l_H, force_N;
    double B_gap_T;          /* the magnets' mean gap field over the (upper) bundle */
    /* Kf(x, i) = F / i as the plant takes it (flat: along the key, the same as kf_N_per_A;
     * round: the coupled Lorentz F_z / i), the magnets' Kf at 0 A (its limit) */
    double kf_force_N_per_A;
} vc_device_point;
vc_status vc_device_solve(vc_device *dev, double x_m, int use_design_current, double i_A,
                          vc_device_point *out, vc_error *err);
/* A coupled solve: the coil at x_m carrying i_A, its current solved with the magnets
 * (the flat kind's half model on a mesh of its own, as `vcoil fem --symmetry half`
 * solves it; the round kind's axisymmetric solve, after vc_device_round_geom_check):
 * the force by Lorentz and by Maxwell stress, dpsi/di of the active part (no end
 * turns), the magnets' own Kf (Bl) at x_m where the solve gives it (round: always;
 * flat: at 0 A, else NAN), and the magnets' worst reverse field (the demagnetisation
 * check, docs/fem.md "Magnets"): away from their corners (the check's) with its place,
 * and the element peak. */
typedef struct {
    double H_far_reverse_A_per_m, xy_m[2];
    double H_reverse_A_per_m;
} vc_device_magnets;
typedef struct {
    double force_N, force_stress_N, l_incremental_H, kf_magnets_N_per_A;
    vc_device_magnets magnets;
    double kf_N_per_A; /* the solve's Kf as the plant takes it (flat: along the key,
                          vc_fem_kf_along_key; round: Bl) */
} vc_device_coupled;
vc_status vc_device_solve_coupled(vc_device *dev, double x_m, double i_A, vc_device_coupled *out,
                                  vc_error *err);
/* The same at rest, the magnets' fields alone. */
vc_status vc_device_magnet_reverse(vc_device *dev, double i_A, vc_device_magnets *out,
                                   vc_error *err);
/* The reluctance force (1/2) i^2 dL/dx at (x_m, i_A) by virtual work at constant
 * current (Woodson & Melcher, Electromechanical Dynamics, 3.1), dL/dx by central
 * differences of two FEM solves dx_m apart. */
vc_status vc_device_reluctance(vc_device *dev, double x_m, double i_A, double dx_m,
                               double *F_N, vc_error *err);

/* ---- plant tables (device_table.c) ----
 * The incremental inductance L_inc(x, i) = dpsi/di and the force constant Kf(x, i) = F / i
 * (vc_device_point.kf_force_N_per_A) over a grid, one FEM solve a point giving both:
 * L_H[j * ni + m] and kf_N_per_A[j * ni + m] at the position y_m[j] (as the plant gives it,
 * y = -x: the coil at vc_device_solve's x = -y from rest) and the current i_A[m], both
 * strictly increasing (at most VC_DEVICE_LXI_MAX each), for vc_tran_params.lxi
 * (vc_ctl_lxi_tran). VC_ERR_INPUT for a device built without the FEM, VC_ERR_USAGE for
 * a bad grid. */
enum { VC_DEVICE_LXI_MAX = 64 };
typedef struct {
    int ny, ni;                /* 0 positions: neither table */
    double *y_m, *i_A;
    double *L_H;               /* NULL: no L table (note says why) */
    double *kf_N_per_A;        /* Kf(x, i) from the same solves (the plant's Kf: along the
                                  key for the flat kind, F_z / i for the round one); NULL: no
                                  Kf table (kf_note says why) */
    int solves;                /* the FEM solves it took */
    vc_device_source source;   /* VC_DEVICE_FEM */
    char note[256];            /* L's: what exactly (the kind's FEM, the grid), or why none */
    char kf_note[256];         /* Kf's, the same */
} vc_device_lxi;
vc_status vc_device_l_table(vc_device *dev, const double *y_m, int ny, const double *i_A, int ni,
                            vc_device_lxi *out, vc_error *err);
/* The plant's tables for a simulation over the travel [y_lo_m, y_hi_m] (plant positions, as
 * above) with currents up to i_max_A (the drive's): VC_DEVICE_LXI_PLANT_NY positions x the
 * currents -i_max, 0, +i_max (0 A only for linear iron, iron.mu_r: dpsi/di does not depend on
 * i there, and a Kf(x) of one current is the stroke's), `what` the tables wanted
 * (VC_DEVICE_LXI_L, VC_DEVICE_LXI_KF; a table not wanted is not built, its note saying so).
 * Five probes first (the travel's ends and middle at 0 A, the middle at -+i_max), and where
 * their L spread (max / min - 1) is below VC_DEVICE_LXI_FLAT and Kf is wanted, the ends at
 * -+i_max too: when the L spread and Kf's largest spread over the currents at a position
 * are both below VC_DEVICE_LXI_FLAT the tables would be flat, so none is built (out->ny 0,
 * the notes say so and by how much); else the other points are solved (the probes reused),
 * L kept when its probes' spread reaches VC_DEVICE_LXI_FLAT, Kf when its spread over the
 * currents at some position of the full grid does. */
enum { VC_DEVICE_LXI_PLANT_NY = 5 };
enum { VC_DEVICE_LXI_L = 1, VC_DEVICE_LXI_KF = 2 };
#define VC_DEVICE_LXI_FLAT 0.005
vc_status vc_device_l_table_plant(vc_device *dev, double y_lo_m, double y_hi_m, double i_max_A,
                                  int what, vc_device_lxi *out, vc_error *err);
void vc_device_lxi_free(vc_device_lxi *t);

/* ---- what a kind supports: the one refusal table ----
 * VC_OK when `command` (as the CLI names it: "size --sweep", "haptic", ...) or a
 * feature ("analytic model", "planar FEM", "axisymmetric FEM", "flat presizing", "round
 * presizing": each an engine of vc_device_engines_of, below; vcoil run picks its parts by
 * the engines themselves) runs for the actuator kind, else VC_ERR_INPUT naming the kind
 * and the reason. So a command asks for a feature or an engine, never for a kind,
 * and a new kind adds its refusals here. */
vc_status vc_device_supports(int kind, const char *command, vc_error *err);

/* ---- the engines a kind runs on ----
 * Each kind's ops fill them (device_int.h): a stage whose physics differs by kind (the
 * FEM that `fem` and the study solve, the model `model` prints, the problem `size`
 * solves) picks the engine, never the kind, so a third kind on these engines touches
 * src/device only (docs/architecture.md, "How a kind is added"). */
typedef enum {
    VC_DEVICE_FEM_PLANAR,       /* the planar cross-section (fem_actuator.c; vc_device_fem_request) */
    VC_DEVICE_FEM_AXISYMMETRIC  /* the (r, z) model (fem_axi*.c; vc_fem_round_solve) */
} vc_device_fem_engine;
typedef enum {
    VC_DEVICE_CIRCUIT_FLAT,     /* the flat circuit (paper 2.5, actuator.h) and its presizing
                                   problem in (h_b, l_b) (vc_sizing_new) */
    VC_DEVICE_CIRCUIT_DISC      /* the round winding and the disc circuit with leakage
                                   (actuator_round.c) and the winding's problem in (height,
                                   depth) (vc_sizing_new_round) */
} vc_device_circuit;
typedef struct {
    vc_device_fem_engine fem;
    vc_device_circuit circuit;
} vc_device_engines;
/* The kind's engines; VC_ERR_INPUT for a kind vcoil does not model. */
vc_status vc_device_engines_of(int kind, vc_device_engines *out, vc_error *err);

/* ---- the round kind's design-to-engine guard (device_round.c) ----
 * A round design's (r, z) geometry as the FEM builds it (the pieces must fit) and a
 * lower bound of its triangle count against the mesher's cap: VC_ERR_INPUT before any
 * meshing or sizing when either fails (issue 27: round size accepted geometry the FEM
 * refused; fine sizes meshed for tens of seconds). */
vc_status vc_device_round_geom_check(const vc_design *d, vc_error *err);

/* ---- the flat kind's design-to-engine mapping (device_flat.c) ---- */

/* The cross-section geometry of a flat design, the coil at position_m from rest (the
 * mesh gets position_m + the rest offset, from the field's centre); symmetry -1: the
 * design's fem.symmetry, the half model where the quarter cannot hold the coil off the
 * centre (an explicit quarter there: VC_ERR_USAGE). magnet.height = auto takes the
 * sizing's layout (the magnets h_b + 2 (stroke + overhang), the stroke the coil's
 * largest distance from the field's centre over the profiles, docs/sizing.md). */
vc_status vc_device_mesh_geom(const vc_design *d, double position_m, int symmetry,
                              vc_mesh_geom *g, vc_error *err);
/* The mesher's options of a design (fem.min_angle, fem.size_scale). */
void vc_device_mesh_opts(const vc_design *d, vc_mesh_opts *mo);
/* The magnetostatic solver's inputs of a design with its analytic model a (turns),
 * everything but in->geom and in->current_A; iron receives the B-H file's path that
 * in->iron_path points to. */
void vc_device_fem_inputs(const vc_design *d, const vc_actuator *a, vc_fem_actuator_in *in,
                          char *iron, size_t iron_size);
/* The model an FEM solve uses: symmetry (-1: fem.symmetry), or the half model where
 * the quarter cannot hold the coil at position_m (from the field's centre) or the
 * current is above the drive's (the quarter freezes the iron's permeability at the
 * magnets' field). */
int vc_device_fem_symmetry(const vc_design *d, int symmetry, double position_m, double current_A);
/* The quarter model superposes the coil on the magnets' field, so its Jacobian step is
 * dpsi/di at 0 A; at a current (in->current_A != 0) out->L_incremental_H and
 * L_incremental_total_H (with out->L_end_H) come from the half model's coupled solve there
 * (SPEC "Third wave": L_incremental_H at the solve's current). Nothing for other models. */
vc_status vc_device_quarter_incremental(const vc_design *d, const vc_fem_actuator_in *in,
                                        vc_fem_actuator_out *out, vc_error *err);

/* A profile from a CSV path or a built-in kind (soft, double-blow, ...) generated by
 * the grand-action model with the parameters in `action` (NULL or absent: the built-in
 * copy); the flat layout reads the profiles' stroke with it. */
vc_status vc_device_get_profile(const char *spec, const char *action, vc_profile **out,
                                vc_error *err);

/* `vcoil fem --current-sweep` for every kind (device_current.c, docs/fem.md "Large-signal
 * parameters"): 2..VC_DEVICE_CURRENT_MAX currents. */
enum { VC_DEVICE_CURRENT_MAX = 200 };
typedef struct {
    int n;
    double position_m;
    double i_A[VC_DEVICE_CURRENT_MAX], F_N[VC_DEVICE_CURRENT_MAX], F_stress_N[VC_DEVICE_CURRENT_MAX];
    double Bl_eff_N_per_A[VC_DEVICE_CURRENT_MAX]; /* F(i) / i (NAN at i = 0) */
    double Bl0_N_per_A;                           /* the magnets' Bl at this position */
    double Le_H[VC_DEVICE_CURRENT_MAX];           /* Le(i): dpsi/di at each current */
    int flat;                                     /* 1: the planar FEM's (the rendering's words) */
} vc_device_current_result;

/* F(i) at one position (position_m, from rest) for steps currents from i_from to i_to, the
 * coil's current solved with the magnets (vc_device_solve_coupled: the flat half
 * model, the round axisymmetric solve): the force by Lorentz and stress and F / i
 * against the magnets' Bl (Bl0, a solve at 0 A where no step gives it), which shows the
 * armature reaction and the reluctance force; Le(i) the active part's incremental L
 * (no end turns). csv (may be NULL): vc_device_current_csv. */
vc_status vc_device_current_sweep(const vc_design *d, double position_m, double i_from_A,
                                  double i_to_A, int steps, const char *csv,
                                  vc_device_current_result *r, vc_error *err);
/* The F(i) table of either kind (i_A, F_N, F_stress_N, Kf_eff_N_per_A (flat) or
 * Bl_eff_N_per_A (round), Le_H): the one writer. */
vc_status vc_device_current_csv(const char *path, const vc_device_current_result *r, vc_error *err);

/* ---- the flat kind's FEM request and Kf over the stroke (device_stroke.c, docs/fem.md) ---- */

/* What one planar solve asks for. */
typedef struct {
    int symmetry;       /* vc_symmetry, -1: fem.symmetry (the half model off the field's
                           centre or above the drive's current) */
    double current_A;   /* through the coil's turns */
    int current_design; /* 1: the current at coil.j_design instead */
    double position_m;  /* the coil's displacement from rest (+ as the key goes down) */
    vc_log_fn log;      /* progress and the model's changes (may be NULL) */
    void *log_user;
} vc_device_fem_req;

/* The solver's inputs for d and q: the analytic model p, a at the design, the geometry
 * through vc_device_mesh_geom, the current; iron holds the B-H path in points to. An
 * explicit quarter model above drive.current_max is logged as untrustworthy, an automatic
 * one becomes the half model. */
vc_status vc_device_fem_request(const vc_design *d, const vc_device_fem_req *q, vc_actuator_params *p,
                                vc_actuator *a, vc_fem_actuator_in *in, char *iron, size_t iron_size,
                                vc_error *err);

enum { VC_DEVICE_STROKE_MAX = 200 };

typedef struct {
    vc_device_fem_req fem; /* symmetry -1: half; current 0: the design current */
    double x_from_m, x_to_m;
    int steps;           /* 2..VC_DEVICE_STROKE_MAX */
    const char *csv, *plot; /* the table (`vcoil fit kfx` reads it) and figure, NULL: none */
    int zero_current;    /* 1: current 0 means 0 A (the cogging force; Kf NaN) */
    int jobs;            /* threads for the positions (0: every online core); the
                            results are the same bits for any number */
    int remesh;          /* 1: every position meshed and solved cold with every figure (the
                            previous method; a row of keys always) */
} vc_device_stroke_opts;

typedef struct {
    int n;
    double x_m[VC_DEVICE_STROKE_MAX], i_A[VC_DEVICE_STROKE_MAX], F_N[VC_DEVICE_STROKE_MAX];
    double F_stress_N[VC_DEVICE_STROKE_MAX], Kf_N_per_A[VC_DEVICE_STROKE_MAX];
    const char *symmetry;  /* of the solves */
    double turns;
    int imax;              /* index of the largest Kf */
    double loss_lo, loss_hi; /* 1 - Kf/Kf_max at the two ends */
    double x_limit_lo_m, x_limit_hi_m; /* where Kf falls to 82 % of it; NAN: not reached */
    /* the large-signal figures (vc_fem_klippel, referred to the sample nearest x = 0):
     * Le(x) the incremental dpsi/di at the stroke's current (active length), the frozen
     * secant beside it, the reluctance force (1/2) i^2 dLe/dx, X_Bl, X_L, x_sym */
    double Le_H[VC_DEVICE_STROKE_MAX], L_secant_H[VC_DEVICE_STROKE_MAX], F_rel_N[VC_DEVICE_STROKE_MAX];
    int i0;
    vc_fem_klippel klippel;
    double Kf_end_N_per_A[VC_DEVICE_STROKE_MAX]; /* Kf with the end effect along the key (the
                                                 plant's; Kf_N_per_A times Kf_end_factor) */
    /* x_m is the displacement from rest (the profiles' convention, the plant's Kf(x));
     * the coil is at x_centre_m = x_m + rest_offset_m from the field's centre */
    double x_centre_m[VC_DEVICE_STROKE_MAX], rest_offset_m;
} vc_device_stroke_result;

/* Kf, the force, Le and the secant L at steps positions from x_from_m to x_to_m (from
 * rest), Kf's 82 % limits and Klippel's figures (vc_fem_klippel_limits). */
vc_status vc_device_stroke(const vc_design *d, const vc_device_stroke_opts *o, vc_device_stroke_result *r,
                          vc_error *err);

/* The round kind's stroke (the axisymmetric FEM on sliding meshes, fem_axi_stroke.c): the
 * magnets' Bl(x) and the small-signal Le(x), the force at the current (the design current
 * when 0, unless zero_current) and the reluctance force over x_from_m .. x_to_m (3 or more
 * steps); Klippel's X_Bl (82 %) and X_L (10 %) displacement limits. The CSV (x_m, i_A,
 * F_N, F_stress_N, Kf_N_per_A = Bl, Le_H, F_reluctance_N, Le_i_H, L_secant_H) is one
 * `vcoil fit kfx` reads; o->plot is not drawn. */
typedef struct {
    int n;
    double x_m[VC_DEVICE_STROKE_MAX], i_A[VC_DEVICE_STROKE_MAX], F_N[VC_DEVICE_STROKE_MAX];
    double F_stress_N[VC_DEVICE_STROKE_MAX];
    double Bl_N_per_A[VC_DEVICE_STROKE_MAX]; /* the magnets' Bl(x) (Lorentz of 1 A) */
    double Le_H[VC_DEVICE_STROKE_MAX];       /* small-signal Le(x): dpsi/di at 0 A */
    double F_rel_N[VC_DEVICE_STROKE_MAX];    /* (1/2) i^2 dLe/dx (centred differences) */
    double turns;
    int i0;                               /* the sample nearest the rest position */
    double X_Bl_lo_m, X_Bl_hi_m;          /* Bl down to 82 % of Bl(rest); NAN: not reached */
    double X_L_lo_m, X_L_hi_m;            /* Le changed by 10 % from Le(rest); NAN: not reached */
    double Le_i_H[VC_DEVICE_STROKE_MAX];     /* Le(x, i): dpsi/di at the stroke's current */
    double L_secant_H[VC_DEVICE_STROKE_MAX]; /* the frozen secant L(x) (vc_fem_round_out.L_H) */
    double x_sym_m;                       /* Bl's symmetry point (vc_fem_klippel) */
    double Bl_i_N_per_A[VC_DEVICE_STROKE_MAX]; /* Bl(x, i) = F / i at the stroke's current */
    double rest_offset_m;                 /* x_m are from rest; the coil sits at x_m +
                                             rest_offset_m from the field's centre */
} vc_device_round_stroke_result;
vc_status vc_device_round_stroke(const vc_design *d, const vc_device_stroke_opts *o,
                                vc_device_round_stroke_result *r, vc_error *err);

/* ---- the magnets' demagnetisation check (device_demag.c, docs/fem.md "Magnets") ----
 * The worst reverse field in the magnet elements (vc_fem_magnet_reverse_H) farther than
 * fem.corner_distance from the magnets' corners, with the coil at rest carrying +i and
 * -i, for each profile's peak current, against the knee HcJ at magnet.temperature
 * (vc_design_magnet_hcj); margin = 1 - H_reverse / HcJ, the check fails below 0. The
 * element peak (a corner's, mesh-dependent) is reported beside it. Both kinds (the
 * flat one in the half model, coupled: vc_device_solve_coupled). */
enum { VC_DEVICE_DEMAG_MAX = 16 };
typedef struct {
    char name[64];
    double i_A, H_reverse_A_per_m, xy_m[2], margin; /* away from the corners */
    double H_element_A_per_m;      /* the element peak (at a corner, mesh-dependent) */
    double x_m;                    /* the coil position of the worst field (0: at rest) */
    double kf_N_per_A;             /* the plant's Kf at the peak current, the position
                                      nearest rest (at this magnet temperature) */
} vc_device_demag_row;
typedef struct {
    int skipped;                 /* 1: magnet.hcj none (reason says so) */
    char reason[160];
    double magnet_T_K, hcj_A_per_m, br_T; /* at magnet.temperature */
    int n, worst, pass;
    int n_pos;                   /* coil positions checked (1: at rest) */
    double pos_lo_m, pos_hi_m;   /* their range */
    /* the magnets' temperature from the coil's (thermal.magnet_coupling, set by the
     * caller after the check; coupling 0: magnet.temperature as given) */
    double magnet_T_given_K, coupling, coil_rise_K;
    vc_device_demag_row row[VC_DEVICE_DEMAG_MAX];
} vc_device_demag;
/* The coil at rest. */
vc_status vc_device_demag_check(const vc_design *d, int n, const double *i_peak_A,
                             const char *const *names, vc_device_demag *r, vc_error *err);
/* Along the stroke: each profile's peak, both signs, with the coil at each of the n_pos
 * positions pos_m (from rest, + as the key goes down, as the device takes them; at most
 * VC_DEVICE_DEMAG_POS_MAX), the worst position and its margin per profile. */
enum { VC_DEVICE_DEMAG_POS_MAX = 33 };
vc_status vc_device_demag_check_stroke(const vc_design *d, int n, const double *i_peak_A,
                                    const char *const *names, int n_pos, const double *pos_m,
                                    vc_device_demag *r, vc_error *err);

#endif
