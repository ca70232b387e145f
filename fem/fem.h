/* fem.h - planar magnetostatics in A_z: materials, nonlinear solver, post-processing.
 *
 * Method (docs/architecture.md, "FEM"): div(nu grad A) = -J - curl(nu Br) on first-order
 * triangles (Jin, "The Finite Element Method in Electromagnetics", 3rd ed., ch. 4);
 * B = curl(A e_z) = (dA/dy, -dA/dx). Iron through a monotone B-H curve, magnets
 * with linear recoil B = mu0 mu_rec H + Br, Newton-Raphson with the exact
 * Jacobian and a line search, CHOLMOD for the linear systems.
 *
 * Life cycle: vc_fem_new(mesh) -> vc_fem_set_region / vc_fem_set_bc ->
 * vc_fem_solve -> post-processing -> vc_fem_free. The mesh is borrowed and must
 * outlive the engine. The sparsity pattern and its CHOLMOD analysis are built at
 * the first solve and kept while only sources, materials or Dirichlet/Neumann
 * choices change (essential conditions are eliminated inside a fixed pattern);
 * switching the open boundary on or off rebuilds them.
 *
 * All quantities are SI and per metre of depth unless named otherwise. */
#ifndef VC_FEM_H
#define VC_FEM_H

#include <stddef.h>

#include "core/consts.h"
#include "core/design.h"
#include "core/error.h"
#include "mesh/mesh.h"

/* Vacuum permeability, H/m: the one value (core/consts.h). */
#define VC_FEM_MU0 VC_MU0

/* ---------------------------------------------------------------- B-H curves */

/* A monotone B-H curve: Steffen spline of H(B) through the table (M. Steffen,
 * A&A 239 (1990) 443), so dH/dB > 0 and the energy density w(B) = int H dB is
 * convex; above the last point dB/dH decays smoothly to mu0 (never below).
 * Opaque; vc_fem_bh_free(NULL) is fine. */
/* How closely the iron's overhang past the magnets' ends along the key must match its
 * overhang past their top in the cross-section (vc_fem_actuator_in.iron_length_m): 0.1 mm,
 * where 5 mm of overhang moves the end factor by 0.1 % (docs/fem.md, "Kf along the key"). */
#define VC_FEM_END_OVERHANG_TOL_M 1e-4

typedef struct vc_fem_bh vc_fem_bh;

/* From arrays (copied): n >= 3 points, (H[0], B[0]) = (0, 0), H and B strictly
 * increasing, all finite. `name` (may be NULL) is used in messages. VC_ERR_INPUT
 * naming the offending point otherwise. */
vc_status vc_fem_bh_new(const double *H_A_per_m, const double *B_T, int n, const char *name,
                        vc_fem_bh **out, vc_error *err);
/* From a CSV file `H_A_per_m,B_T` (docs/architecture.md); errors name the file and line. */
vc_status vc_fem_bh_read(const char *path, vc_fem_bh **out, vc_error *err);
void vc_fem_bh_free(vc_fem_bh **c);

/* H(B) for B >= 0, with dH/dB (may be NULL). */
double vc_fem_bh_H(const vc_fem_bh *c, double B_T, double *dH_dB);
/* B(H) for H >= 0 (the inverse, by safeguarded Newton; for tests and reports). */
double vc_fem_bh_B(const vc_fem_bh *c, double H_A_per_m);
/* Reluctivity nu = H/B as a function of b = B^2, and its derivative d nu / d b
 * (may be NULL; finite for b > 0). At b = 0, nu is the initial slope dH/dB(0). */
double vc_fem_bh_nu(const vc_fem_bh *c, double B2_T2, double *dnu_dB2);
/* Energy density w(B) = int_0^B H dB', J/m^3. */
double vc_fem_bh_energy(const vc_fem_bh *c, double B_T);
/* The table's last point and the number of points. */
void vc_fem_bh_info(const vc_fem_bh *c, int *n_points, double *H_last, double *B_last);

/* Magnet grades table (data/materials/magnets.csv: `grade,Br_T,mu_rec`, grade
 * the N number: 35 for N35). */
typedef struct {
    int grade;     /* 35 for N35 */
    double Br_T;   /* remanence at 20 degC, typical */
    double mu_rec; /* relative recoil permeability */
} vc_fem_magnet_grade;
/* Look up "N42" (or "42") in the table at `path`. VC_ERR_INPUT if absent. */
vc_status vc_fem_magnet_lookup(const char *path, const char *grade, vc_fem_magnet_grade *out,
                               vc_error *err);

/* ---------------------------------------------------------------- the solver */

typedef struct vc_fem vc_fem;

typedef enum {
    VC_FEM_MAT_LINEAR = 0, /* constant mu_r */
    VC_FEM_MAT_BH = 1,     /* nonlinear curve (isotropic) */
    VC_FEM_MAT_MAGNET = 2  /* linear recoil: mu_r = mu_rec, remanence Br_T */
} vc_fem_material;
const char *vc_fem_material_str(vc_fem_material m);

/* What one region is made of and carries. */
typedef struct {
    vc_fem_material material;
    double mu_r;               /* LINEAR and MAGNET (recoil permeability) */
    const vc_fem_bh *bh;       /* BH: borrowed, must outlive the engine */
    double Br_T[2];            /* MAGNET: remanence vector (Br times the unit direction) */
    double J_A_per_m2;         /* source current density along +z (any material) */
} vc_fem_region_props;

typedef enum {
    VC_FEM_BC_NEUMANN = 0,   /* natural: flux-normal plane, n x H = 0 */
    VC_FEM_BC_DIRICHLET = 1, /* A = 0: flux-parallel plane, or a far box */
    VC_FEM_BC_OPEN = 2       /* exact exterior of a circle (Dirichlet-to-Neumann map) */
} vc_fem_bc;
const char *vc_fem_bc_str(vc_fem_bc b);

/* Defaults from the region kinds: air and coil mu_r 1, magnets mu_r 1 without
 * Br, iron mu_r 1000 (set a curve); no currents; SYM_X and SYM_Y Neumann, FAR
 * Dirichlet. */
vc_status vc_fem_new(const vc_mesh *m, vc_fem **out, vc_error *err);
void vc_fem_free(vc_fem **f);
/* Added for round actuators (fem_axi.c, docs/round.md): a mesh with
 * axisymmetric = 1 is solved in the (r, z) half-plane for -A_phi (a region's
 * current along +z is along -phi). Everything below then holds per device
 * instead of per metre (areas are volumes 2 pi r dS, forces in N, energy in J,
 * region_integral_A in Wb m^2 = the flux linkage integral int a dV), x and y
 * read r and z, and the radial force component of a whole ring is 0 by
 * symmetry (ignore F[0]). The axis (SYM_X) is always Dirichlet (VC_ERR_INPUT
 * from vc_fem_set_bc otherwise); the open boundary needs the far edges on a
 * half-circle centred at the origin with its ends on the axis (the sphere's
 * Dirichlet-to-Neumann map, fem_axi_open.c; vc_axi_geom.far_circle builds
 * one). Returns 1 for such an engine. */
int vc_fem_axisymmetric(const vc_fem *f);
vc_status vc_fem_set_region(vc_fem *f, int region, const vc_fem_region_props *p, vc_error *err);
void vc_fem_get_region(const vc_fem *f, int region, vc_fem_region_props *p);
/* Boundary condition for every edge with this tag. OPEN needs the tagged edges
 * to lie on a circle centred at the origin (VC_ERR_INPUT otherwise, at solve). */
vc_status vc_fem_set_bc(vc_fem *f, vc_boundary_tag tag, vc_fem_bc bc, vc_error *err);
/* Frozen permeability: 1 makes every element keep the secant reluctivity of the
 * current solution (a linear problem, for superposing the coil's field on the
 * magnets' operating point); 0 returns to the curves. VC_ERR_INPUT if there is
 * no solution yet. */
vc_status vc_fem_set_frozen(vc_fem *f, int frozen, vc_error *err);

typedef enum {
    VC_FEM_LIN_REFACTOR = 0, /* Cholesky of the exact Jacobian at every Newton step */
    VC_FEM_LIN_PCG = 1       /* CG on the exact Jacobian preconditioned by the last
                                factorisation; refactor when CG stalls */
} vc_fem_linear;
const char *vc_fem_linear_str(vc_fem_linear l);

typedef struct {
    double rtol;          /* relative residual |r| / |f| to reach (1e-10) */
    int max_newton;       /* cap on Newton steps (40) */
    int max_backtrack;    /* cap on line-search evaluations per step (20) */
    vc_fem_linear linear; /* VC_FEM_LIN_PCG */
    int max_cg;           /* CG iterations before a refactorisation (40) */
    int cg_refresh;       /* refactor at the next step when CG needed more (12) */
    int warm_start;       /* 1: start from the previous solution (0: from A = 0) */
    double init_B_T;      /* > 0: first step from A = 0 with the curves' secant at this
                             |B| instead of the Jacobian at B = 0 (1.5 T) */
} vc_fem_solve_opts;
void vc_fem_solve_opts_default(vc_fem_solve_opts *o);

typedef enum {
    VC_FEM_END_NONE = 0,      /* not solved */
    VC_FEM_END_CONVERGED = 1, /* residual below rtol */
    VC_FEM_END_ZERO = 2,      /* no sources: A = 0 */
    VC_FEM_END_MAX_ITER = -1, /* cap reached */
    VC_FEM_END_LINE_SEARCH = -2 /* no decrease along the Newton direction */
} vc_fem_end;
const char *vc_fem_end_str(vc_fem_end e);

typedef struct {
    vc_fem_end end;
    int newton_iterations; /* Newton steps taken (0 for a linear problem solved directly) */
    double residual;       /* final |r| / |f| (2-norms over free nodes) */
    double residual_history[64]; /* residual before step k, k < min(64, steps + 1) */
    int factorizations;    /* numeric Cholesky factorisations */
    int cg_iterations;     /* total CG iterations */
    int evaluations;       /* residual evaluations in line searches */
    int analyses;          /* symbolic analyses done by this call (0 when reused) */
    double solve_s;        /* wall time of this call */
    double solve_cpu_s;    /* process CPU time of this call (robust on a loaded machine) */
} vc_fem_solve_info;

/* Solve with the current regions and conditions. info may be NULL. Returns
 * VC_ERR_NUMERIC (with the residual in the message) when the cap is reached or
 * the line search fails; the last iterate is kept. log may be NULL. */
vc_status vc_fem_solve(vc_fem *f, const vc_fem_solve_opts *o, vc_fem_solve_info *info,
                       vc_log_fn log, void *user, vc_error *err);

const vc_mesh *vc_fem_mesh(const vc_fem *f);
/* Forget the numeric factorisation kept for reuse as a preconditioner (the
 * symbolic analysis stays): the next solve starts with a fresh one. For
 * benchmarks that time cold solves. */
void vc_fem_drop_factor(vc_fem *f);
/* Added for stroke sweeps (fem_stroke.c). Node pairs (2 n ints, i <= j) the sparsity
 * pattern holds beyond the mesh's triangles: a sliding band's couplings over a whole
 * sweep (vc_mesh_slide_pairs), so one symbolic analysis serves every position. Drops
 * the pattern; the next solve builds and analyses it. */
vc_status vc_fem_set_extra_pairs(vc_fem *f, const int *pairs, int n, vc_error *err);
/* The engine's mesh moved in place (coordinates; triangles within the pattern and its
 * extra pairs; the same nodes, regions and boundary edges, the far boundary unmoved):
 * element geometry and scatter map again. The pattern, its analysis, the last
 * factorisation (the next solve's preconditioner) and the solution stay.
 * VC_ERR_INPUT for a folded triangle or a pair outside the pattern. */
vc_status vc_fem_mesh_moved(vc_fem *f, vc_error *err);
/* What the engine's solves have cost so far, summed over vc_fem_solve calls: Newton
 * steps, numeric factorisations, CG iterations, symbolic analyses (benchmarks). */
enum { VC_FEM_COUNT_NEWTON, VC_FEM_COUNT_FACTOR, VC_FEM_COUNT_CG, VC_FEM_COUNT_ANALYSE,
       VC_FEM_COUNTS };
void vc_fem_solve_counts(const vc_fem *f, long count[VC_FEM_COUNTS]);
/* Wall time of the last CHOLMOD symbolic analysis (0 before the first solve). */
double vc_fem_analyse_s(const vc_fem *f);
/* Nodal A_z (Wb/m), n_nodes values, owned by the engine (NULL before a solve). */
const double *vc_fem_potential(const vc_fem *f);
/* Initial guess from another engine's solution on a mesh of the same geometry
 * (nested iteration: a coarse solve first), interpolated at this mesh's nodes.
 * Use with warm_start = 1. */
vc_status vc_fem_interpolate_from(vc_fem *f, vc_fem *src, vc_error *err);
/* Replace the solution (n_nodes values, copied), e.g. to post-process a sum. */
vc_status vc_fem_set_potential(vc_fem *f, const double *A, vc_error *err);

/* ------------------------------------------------------- post-processing (fem_post.c)
 * Per metre of depth, over the modelled part of the domain only (symmetric
 * models are not scaled here; vc_fem_actuator_solve scales them). */

/* Per-element B (2 * n_tri: Bx, By), for the current solution; caller's buffer. */
void vc_fem_element_B(const vc_fem *f, double *B_T);
/* Per-element |B| and per-node |B| (area-weighted mean of the adjacent elements). */
void vc_fem_element_absB(const vc_fem *f, double *absB_T);
void vc_fem_node_absB(const vc_fem *f, double *absB_T);
/* B at a point (in the element containing it). VC_ERR_INPUT if outside the mesh. */
vc_status vc_fem_B_at(vc_fem *f, double x, double y, double B_T[2], vc_error *err);
/* n >= 2 samples from (x0,y0) to (x1,y1) inclusive: xy (2n, may be NULL) and B
 * (2n); points outside the mesh get NaN. */
vc_status vc_fem_B_line(vc_fem *f, double x0, double y0, double x1, double y1, int n,
                        double *xy, double *B_T, vc_error *err);
/* Regular grid (row-major, ny rows of nx, x fastest) of |B| and A (either may be
 * NULL); NaN outside the mesh. */
vc_status vc_fem_sample_grid(vc_fem *f, double x0, double x1, int nx, double y0, double y1,
                             int ny, double *absB_T, double *A_Wb_per_m, vc_error *err);
/* Area-weighted mean of B over a region, and the region's area (may be NULL). */
void vc_fem_region_mean_B(const vc_fem *f, int region, double B_T[2], double *area_m2);
/* Integral of A over a region (Wb). */
double vc_fem_region_integral_A(const vc_fem *f, int region);
/* Integral of B over the part of the rectangle rect_m = {xmin, ymin, xmax, ymax} that
 * the mesh covers (T m^2, exact for the element-wise constant B: every triangle
 * clipped to the rectangle), and that part's area (may be NULL). Planar meshes only
 * (VC_ERR_INPUT for an axisymmetric one); no solution yet: zero. */
vc_status vc_fem_rect_integral_B(const vc_fem *f, const double rect_m[4], double BdS_T_m2[2],
                                 double *area_m2, vc_error *err);

/* Peak element |B| in a region and where (element centroid). With
 * exclude_m > 0 only elements whose centroid is farther than exclude_m from
 * every singular point of the region's outline count: nodes where the outline
 * turns by more than 5 degrees or branches, and nodes where three or more
 * regions meet (another region's corner on a straight face, e.g. a magnet's
 * corner on the iron). Symmetry cuts are not outline. The one-element peak at
 * such a point grows without bound under refinement, this one converges.
 * Returns VC_ERR_INPUT if no element qualifies. */
vc_status vc_fem_region_peak_B(const vc_fem *f, int region, double exclude_m, double *Bmax_T,
                               double xy[2], vc_error *err);

/* Lorentz force per metre, F = int J e_z x B dS (Jin eq. 4.x; FEMM manual 3.3.1),
 * over the regions with in_body[r] != 0. J_A_per_m2 (n_regions, may be NULL):
 * current densities to use instead of the engine's (to take the force of a
 * coil on a field solved without its current). */
void vc_fem_force_lorentz(const vc_fem *f, const int *in_body, const double *J_A_per_m2,
                          double F_N_per_m[2]);
/* Maxwell-stress force per metre on the regions with in_body[r] != 0, as the
 * weighted stress-tensor volume integral F = -int T grad g dS over an air shell
 * of width shell_m around the body (g = 1 on it, 0 beyond; Henrotte et al.,
 * COMPEL 23 (2004); FEMM's "weighted stress tensor"). With A_other != NULL the
 * interaction force of the field pair is returned instead: 2 int T(B, B_other)
 * (the force of a coil field on a magnet field when solved separately).
 * VC_ERR_INPUT if the shell reaches a non-air element. */
vc_status vc_fem_force_stress(const vc_fem *f, const int *in_body, double shell_m,
                              const double *A_other, double F_N_per_m[2], vc_error *err);
/* Magnetic energy per metre (J/m): sum over elements of w(B) area, with
 * w = int H dB for curves, nu B^2 / 2 for linear materials, nu |B - Br|^2 / 2
 * for magnets, plus the exterior's (1/2) A.K_open A with the open boundary. */
double vc_fem_energy(const vc_fem *f);
/* The incremental problem (fem_incremental.c): dA (n_nodes, caller's) solving
 * J(A_op) dA = f with the exact Newton Jacobian at A_op (tangent reluctivity with
 * its dnu/dB^2 term; curves, never the frozen secant) and the engine's current
 * sources as f. With a coil's unit current as the only source, dA is dA/di at
 * the operating point A_op and its linkage dpsi/di, the incremental inductance.
 * Leaves the factorisation as the next solve's preconditioner. */
vc_status vc_fem_incremental_solve(vc_fem *f, const double *A_op, double *dA, vc_error *err);
/* The worst reverse field in the magnets of the current solution (fem_demag.c):
 * per magnet element H = (B - Br) / (mu0 mu_rec) and its component against the
 * magnetisation, -H . Br/|Br|, the largest over every element of every magnet
 * region with a remanence (> 0: opposing it), where (the element's centroid; r, z
 * when axisymmetric) and in which region; and the same over the elements farther
 * than exclude_m from the singular points of the magnet's outline (its corners and
 * junctions, as vc_fem_region_peak_B: the corner field is singular, so the element
 * peak grows with refinement while this one converges; NaN when no element
 * qualifies). VC_ERR_INPUT without a solution or without a magnet carrying
 * remanence. */
typedef struct {
    double H_reverse_A_per_m;     /* every element (mesh-dependent at corners) */
    double xy_m[2];
    int region;
    double H_far_reverse_A_per_m; /* farther than exclude_m from corners (converges) */
    double far_xy_m[2];
} vc_fem_magnet_field;
vc_status vc_fem_magnet_reverse_H(const vc_fem *f, double exclude_m, vc_fem_magnet_field *out,
                                  vc_error *err);

/* ---------------------------------------------------- the actuator (fem_actuator.c) */

typedef struct {
    vc_mesh_geom geom;      /* geometry, symmetry and far boundary (outer_circle) */
    vc_mesh_opts mesh;      /* mesher options */
    const vc_fem_bh *iron;  /* iron curve (borrowed), or NULL to read iron_path */
    const char *iron_path;  /* B-H CSV, used when iron == NULL */
    double iron_mu_r;       /* > 0: linear iron of this mu_r instead of the curve (iron.mu_r) */
    double magnet_length_m; /* the magnets' length along the key, for Kf_end_N_per_A;
                               0: the active length */
    double iron_length_m;   /* the iron's; 0: the magnets'. Another length must run past
                               the magnets' ends as far as the cross-section's iron runs
                               past their top (geom.iron_height / 2 - magnet_gap / 2 -
                               magnet_height, within VC_FEM_END_OVERHANG_TOL_M), else
                               VC_ERR_INPUT: the end model takes its end from there */
    double Br_T, mu_rec;    /* magnets */
    double turns;           /* N */
    double current_A;       /* I through the N turns; 0: magnets only */
    double length_m;        /* active length l (the planar depth) */
    int open_boundary;      /* 1: exact open boundary (needs geom.outer_circle), 0: A = 0 */
    double corner_exclude_m;/* for B_iron_far_max_T (default 1 mm) */
    int nested;             /* 1: start Newton from a coarse mesh's solution (4x the
                               edge lengths) when the mesh exceeds 20k triangles */
    vc_fem_solve_opts solve;
    vc_fem *start;          /* borrowed, may be NULL: Newton starts from this engine's
                               solution interpolated at the new mesh's nodes (a nearby
                               design's; instead of the nested coarse solve) */
    unsigned skip;          /* VC_FEM_SKIP_* flags: post-processing steps the caller does
                               not use (0, the default: every output); the outputs computed
                               are the same bits as with 0, the skipped ones NaN. One
                               exception: the secant and incremental steps run CG on the
                               main Newton's factorisation and factorise only when that
                               fails, which leaves their factorisation as the
                               preconditioner of the solves after them on the engine (the
                               magnets-alone solve of a coupled run, a later resolve), so
                               without them those agree to the Newton tolerance, not
                               always to the bit */
} vc_fem_actuator_in;
/* What vc_fem_actuator_in.skip may leave out (a many-point study reads Kf and L only). */
enum {
    VC_FEM_SKIP_IRON = 1u,        /* B_iron_max_T, B_iron_far_max_T, B_wall_mid_T */
    VC_FEM_SKIP_L = 2u,           /* the coil's frozen-permeability field: L_H, L_energy_H,
                                     L_total_H (and, without current, Kf_stress_N_per_A,
                                     which needs that field) */
    VC_FEM_SKIP_STRESS = 4u,      /* Kf_stress_N_per_A, force_stress_N */
    VC_FEM_SKIP_INCREMENTAL = 8u, /* L_incremental_H, L_incremental_total_H */
    VC_FEM_SKIP_LINKAGE = 16u,    /* the magnets-alone solve of a coupled run:
                                     flux_linkage_magnet_Wb, flux_linkage_coil_Wb */
    VC_FEM_SKIP_CENTER = 32u,     /* B_gap_center_T of one key (a point location: a
                                     search grid over a moved mesh per position) */
    VC_FEM_SKIP_MAGNET = 64u      /* H_magnet_reverse_A_per_m, H_magnet_far_reverse_A_per_m
                                     (the outlines' corners searched per solve) */
};
void vc_fem_actuator_in_default(vc_fem_actuator_in *in);

/* What vc_fem_actuator_in_from_design takes besides the design. */
typedef struct {
    double position_m;  /* coil displacement along +y (half and full models) */
    int symmetry;       /* a vc_symmetry, or -1 for the design's fem.symmetry */
    int current_design; /* 1: the analytic model's design current (i_design at coil.j_design) */
    double current_A;   /* otherwise: this current (0: magnets only) */
} vc_fem_design_opts;
void vc_fem_design_opts_default(vc_fem_design_opts *o);
/* The solver's inputs for a design: geometry (vc_mesh_geom_from_design), mesher
 * and Newton options from fem.*, magnets, turns N and design current from the
 * analytic model (src/actuator), active length, open boundary when fem.outer is
 * open. The iron's B-H file is data/materials/<iron.material>.csv, or
 * iron.material itself when it holds a '/'; the path is written into the
 * caller's iron_path buffer (size iron_size), which in->iron_path points to and
 * which must outlive *in. VC_ERR_INPUT when the coil cannot be evaluated or the
 * path does not fit. */
vc_status vc_fem_actuator_in_from_design(const vc_design *d, const vc_fem_design_opts *o,
                                         vc_fem_actuator_in *in, char *iron_path,
                                         size_t iron_size, vc_error *err);

/* ------------------------------------------ round actuators (fem_axi_actuator.c)
 * A round design (actuator.kind = round, docs/round.md) solved on its (r, z)
 * half-plane (mesh/mesh.h vc_mesh_axi_geom_from_design). Same key names as the
 * planar solve where the meaning carries over; values for the whole device. */
typedef struct {
    int nodes, triangles, newton_iterations;
    double residual;
    double turns, current_A;  /* N and the coupled solve's current */
    double B_gap_mean_T;      /* magnets only: mean B_r over the coil's section */
    double B_gap_center_T;    /* magnets only: B_r at the coil section's centre */
    double B_iron_max_T;      /* magnets only: the iron's peak |B| away from corners and
                                 junctions (fem.corner_distance; vc_fem_region_peak_B) */
    double Kf_N_per_A;        /* Bl: the magnets' force on the coil per ampere (Lorentz) */
    double psi_magnet_Wb;     /* the magnets' flux linkage with the N turns */
    double L_H;               /* coil alone, permeability frozen at the magnets' operating
                                 point: 2 W / I^2 */
    double L_flux_H;          /* the same from the flux linkage */
    double L_incremental_H;   /* dpsi/di at the coupled operating point (magnets and
                                 current_A, 0 included): the coil's step solved with the
                                 exact Newton Jacobian (vc_fem_incremental_solve) */
    double psi_Wb;            /* the N turns' flux linkage in the coupled field at current_A */
    double H_magnet_reverse_A_per_m; /* the magnets' worst reverse field, magnets alone or
                                 coupled at current_A (vc_fem_magnet_reverse_H), and where
                                 (r, z); every element, and farther than fem.corner_distance
                                 from the magnet's corners (converges: the check's) */
    double H_magnet_reverse_xy_m[2];
    double H_magnet_far_reverse_A_per_m;
    double H_magnet_far_reverse_xy_m[2];
    double L_incremental_0_H; /* dpsi/di at zero current (the magnets' operating point):
                                 the small-signal Le(x); the reluctance force's
                                 (1/2) i^2 dLe/dx to second order in i */
    double force_N;           /* coupled (magnets + current_A): Lorentz F_z on the coil */
    double force_stress_N;    /* the same by the weighted Maxwell stress (0 at zero current) */
    double mesh_s, solve_s;
} vc_fem_round_out;

/* One position (coil displaced by position_m along +z) and one current
 * (use_design_current: coil.j_design over the winding section). VC_ERR_INPUT
 * for a design that is not round or does not fit, VC_ERR_NUMERIC when Newton
 * fails. */
vc_status vc_fem_round_solve(const vc_design *d, double position_m, int use_design_current,
                             double current_A, vc_fem_round_out *out, vc_error *err);

/* A round stroke sweep (fem_axi_stroke.c): vc_fem_round_solve at each of n positions
 * x_m[], on jobs threads (0: every online core); the same bits for any jobs.
 * VC_ERR_INPUT for n < 1 or jobs < 0; the first failing position's error (lowest
 * index), prefixed with its position. */
vc_status vc_fem_round_stroke(const vc_design *d, const double *x_m, int n, int use_design_current,
                              double current_A, int jobs, vc_fem_round_out *out, vc_error *err);
/* Threads for jobs: jobs itself (at most 64), or the online cores when jobs <= 0. */
int vc_fem_jobs_auto(int jobs);

/* The field map of a round design (fem_axi_map.c): one coupled solve with the
 * coil at position_m carrying current_A, sampled on an nx x ny grid over the
 * device plus a margin, [0, r1] x [z0, z1] (set here, metres, the model's z):
 * |B| and the flux function psi = 2 pi r A_phi, the flux through the circle of
 * radius r at height z, whose contours are the field lines (Jackson 5.9: an
 * axisymmetric B is tangent to the surfaces r A_phi = const); NaN outside the
 * mesh. seg: the pieces' outlines (x0 y0 x1 y1 per segment). */
typedef struct {
    int nx, ny;
    double r1_m, z0_m, z1_m;
    double *absB_T;  /* nx * ny, row-major (r fastest), malloc'd */
    double *psi_Wb;  /* the same layout */
    int n_seg;
    double seg[16 * 24];
} vc_fem_round_map;
vc_status vc_fem_round_map_solve(const vc_design *d, double position_m, double current_A, int nx,
                                 int ny, vc_fem_round_map *map, vc_error *err);
/* The same, and (vtu_path not NULL) the solution's mesh with |B| per node and per
 * element as VTK (vc_mesh_write_vtu; ParaView), the planar `fem --vtk`'s fields. */
vc_status vc_fem_round_map_solve_vtu(const vc_design *d, double position_m, double current_A,
                                     int nx, int ny, vc_fem_round_map *map, const char *vtu_path,
                                     vc_error *err);
void vc_fem_round_map_free(vc_fem_round_map *map);
/* Turns of a round design: coil.turns, or floor(fill_factor * depth * height / wire area). */
double vc_fem_round_turns(const vc_design *d);

/* ------------------------------------------------- end turns (fem_endturn.c)
 * Closed forms in air (Grover, "Inductance Calculations", 1946; docs/fem.md). */
/* Geometric mean distance of an h x t rectangle from itself: 0.2235 (h + t). */
double vc_fem_rect_gmd(double h_m, double t_m);
/* One rectangular loop a x b of a conductor with GMD gmd_m, by partial inductances. */
double vc_fem_loop_L(double a_m, double b_m, double gmd_m);
/* End-turn inductance of a flat rectangular coil of `turns` turns (fem_endturn.c):
 * active sides length_m long (the mean; the turns nest in the coil's plane from
 * the former outwards), window_m between the bundles, bundles h_m (in the coil's
 * plane) x t_m: the winding in air as ny x nx filament loops, minus length_m
 * times its 2-D inductance per metre. ny cells over the height (1..64), nx
 * about square cells. */
double vc_fem_end_turn_L_n(double turns, double length_m, double window_m, double h_m,
                           double t_m, int ny);
/* The same with ny = 32. */
double vc_fem_end_turn_L(double turns, double length_m, double window_m, double h_m, double t_m);

/* ------------------------------------------ Kf along the key (fem_endeffect.c)
 * The planar Kf corrected for the turns' straight parts (nested, l - h_b + 2u long)
 * against magnets of length magnet_length_m along the key, with the fringe beyond
 * their ends taken from the planar field's own end at the magnets' top (where the
 * magnets and the iron end together; docs/fem.md, "Kf along the key"). On the
 * engine's (magnets') solution; the upper bundle spans bundle_x_m across the gap and
 * bundle_y_m in height, the magnets end at magnet_top_y_m. */
typedef struct {
    double bundle_x_m[2], bundle_y_m[2];
    double magnet_top_y_m, magnet_height_m, gap_m; /* gap: magnet face to face */
    double active_length_m, magnet_length_m;
    double lower_y_m[2];  /* the lower bundle (its return conductors): a turn at height u
                             above the upper bundle's inner edge runs at lower_y_m[1] - u */
    int lower_mirrored;   /* 1: the mesh has no y < 0 (quarter model): the lower bundle's
                             Bx(x, y) is -Bx(x, -y), the magnets' field being odd in y */
} vc_fem_end_in;
typedef struct {
    double factor;   /* Kf / Kf_planar */
    double b_end;    /* b(z) half a sample (h_m / 800) past the magnets' end (near 1/2) */
} vc_fem_end_out;
vc_status vc_fem_end_effect(vc_fem *f, const vc_fem_end_in *in, vc_fem_end_out *out,
                            vc_error *err);

typedef struct vc_fem_actuator vc_fem_actuator; /* mesh + engines, for plots, VTK, sweeps */

typedef struct {
    int nodes, triangles;
    int newton_iterations;  /* of the magnets (or coupled) nonlinear solve */
    double residual;        /* its final relative residual */
    double B_gap_mean_T;    /* mean Bx over the upper coil bundle */
    double B_gap_center_T;  /* Bx at x = 0, mid-height of the upper bundle */
    double B_iron_max_T;    /* largest element |B| in the iron (mesh-dependent at corners) */
    double B_iron_max_xy_m[2];
    double B_iron_far_max_T;/* largest |B| farther than corner_exclude_m from corners (converges) */
    double B_iron_far_max_xy_m[2]; /* where (element centroid) */
    double B_wall_mid_T;    /* mean |B| across the wall's section at y = 0 (converges) */
    double force_N;         /* vertical force on the whole coil, full device, Lorentz */
    double force_stress_N;  /* the same by Maxwell stress (cross-check) */
    double Kf_N_per_A;      /* force / current; at 0 A the magnets' force per ampere (Lorentz) */
    double Kf_lorentz_N_per_A; /* per ampere: Lorentz on the magnets' (quarter) or total field */
    double Kf_stress_N_per_A;  /* per ampere: Maxwell stress (interaction of magnet and coil fields) */
    double L_H;             /* full device, active length only (frozen permeability, flux linkage) */
    double L_energy_H;      /* the same from the coil field's energy, 2 W / I^2 (equal to
                               L_H up to rounding: a consistency check of the post-processing) */
    double flux_linkage_Wb; /* N-turn flux linkage at the given current (total field) */
    /* Added with the end turns (docs/fem.md "Inductance"). JSON keys, when the CLI
     * prints them: the field names (L_total_H, L_end_H, L_incremental_H,
     * L_incremental_total_H, flux_linkage_magnet_Wb, flux_linkage_coil_Wb). */
    double L_end_H;         /* end turns in air (vc_fem_end_turn_L: the two end windings
                               across the window and their coupling to the active sides);
                               a row: n_keys times one coil's (in series, the ends'
                               mutual coupling left out) */
    double L_total_H;       /* L_H + L_end_H: the whole coil, secant (frozen permeability) */
    double L_incremental_H; /* dpsi/di at the operating point, active length: the coil
                               field solved with the exact Newton Jacobian (differential
                               permeability, anisotropic in saturated iron) at the main
                               field, instead of the frozen secant permeability */
    double L_incremental_total_H; /* L_incremental_H + L_end_H */
    double flux_linkage_magnet_Wb; /* the magnets' field's linkage with the coil: 0 by
                               symmetry, not quite 0 on a mesh that is not mirror-symmetric
                               in y (half, full); 0 exactly in the quarter model */
    double flux_linkage_coil_Wb; /* flux_linkage_Wb - flux_linkage_magnet_Wb: the linkage
                               the current makes (what L = psi / i means) */
    double mesh_s, solve_s; /* wall times; solve_s includes the coarse mesh and solve of
                               the nested start */
    int mirror;             /* 4 quarter, 2 half, 1 full: the factor applied */
    /* Kf along the key (vc_fem_end_effect on the main field): Kf_N_per_A times the
     * factor; NaN for a row of keys (fem.keys > 1: not modelled) */
    double Kf_end_N_per_A, Kf_end_factor, end_b_end;
    /* The magnets' worst reverse field (vc_fem_magnet_reverse_H) in the field at the
     * current: the coupled field (half, full), or in the quarter model the magnets'
     * field plus and minus the frozen coil field at current_A (the two signs are the
     * upper and the lower magnets); NaN with VC_FEM_SKIP_L in the quarter model. */
    double H_magnet_reverse_A_per_m;     /* every element (grows at corners) */
    double H_magnet_reverse_xy_m[2];
    double H_magnet_far_reverse_A_per_m; /* farther than corner_exclude_m from the
                                            magnets' corners (converges): the check's */
    double H_magnet_far_reverse_xy_m[2];
    /* A row of keys (geom.n_keys > 1; fem.keys): each key's figures, keys numbered
     * from the left (x < 0) as in the mesh. n_keys is 1 for one actuator, and
     * key[0] then repeats B_gap_mean_T, B_gap_center_T and Kf_lorentz_N_per_A.
     * In the half and quarter models a key left of x = 0 is reported from its
     * mirror image (equal by symmetry). For n_keys > 1 the single-key fields
     * above mean: B_gap_mean_T, B_gap_center_T and Kf_N_per_A the middle key's
     * (key n_keys / 2: for even n_keys the right one of the two equal middle
     * keys); force_N, force_stress_N, Kf_lorentz_N_per_A, Kf_stress_N_per_A,
     * L_H, L_energy_H and flux_linkage_Wb the whole row with every coil in
     * series at the same current; the iron figures the two outer walls (the
     * only iron), B_wall_mid_T the right one's section at y = 0. */
    int n_keys;
    struct {
        double x_center_m;     /* the key's gap centre */
        double B_gap_mean_T;   /* mean Bx over its upper bundle */
        double B_gap_center_T; /* Bx at its bundle centre (mid-height of the upper bundle) */
        double Kf_N_per_A;     /* its coil alone: Lorentz force per ampere with current in
                                  this key's bundles only, l int J_unit Bx dS on the main
                                  field (magnets only when current_A = 0 or in the quarter
                                  model; with current in the half/full models the main field
                                  includes every coil's current, so the neighbours' fields
                                  at that current are in it) */
    } key[VC_MESH_MAX_KEYS];
} vc_fem_actuator_out;

/* Mesh the geometry, solve and post-process. In the quarter model the magnets'
 * field is solved with Neumann on both cuts and the coil's (frozen permeability)
 * with A = 0 on y = 0; the half and full models solve the coupled problem. Then
 * one linear solve of the Newton Jacobian at the main field gives the incremental
 * inductance, and in the half and full models with current a magnets-only solve
 * (warm-started from the main field) gives the magnets' linkage. The mesh's
 * regions are taken from the geometry's layout (VC_ERR_INPUT if they differ).
 * *act (may be NULL) receives the mesh and engines; free with
 * vc_fem_actuator_free. */
vc_status vc_fem_actuator_solve(const vc_fem_actuator_in *in, vc_fem_actuator_out *out,
                                vc_fem_actuator **act, vc_log_fn log, void *user,
                                vc_error *err);
/* Solve again on the same mesh with new sources or materials (same geometry;
 * in->geom and in->mesh are ignored): reuses the mesh and CHOLMOD analysis. */
vc_status vc_fem_actuator_resolve(vc_fem_actuator *act, const vc_fem_actuator_in *in,
                                  vc_fem_actuator_out *out, vc_log_fn log, void *user,
                                  vc_error *err);
const vc_mesh *vc_fem_actuator_mesh(const vc_fem_actuator *act);
/* The layout the mesh was built from (region index, rectangle and role per key). */
const vc_mesh_layout *vc_fem_actuator_layout(const vc_fem_actuator *act);
/* The engine holding the magnets' (quarter) or coupled (half, full) field. */
vc_fem *vc_fem_actuator_engine(vc_fem_actuator *act);
void vc_fem_actuator_free(vc_fem_actuator **act);
/* The plant's Kf of a solve: Kf along the key (Kf_end_N_per_A: the planar Kf
 * corrected for the turns' overlap with the magnets and the fringe beyond their ends,
 * docs/fem.md "Kf along the key") where it is modelled, else (a row of keys) the
 * planar Kf_N_per_A. The one rule `vcoil fem`, the device and the study report. */
double vc_fem_kf_along_key(const vc_fem_actuator_out *out);

/* n independent solves (in[i] -> out[i], as vc_fem_actuator_solve without the actuator)
 * on jobs threads (0: every online core): a sweep of a design key. The same bits for any
 * jobs. On failure *failed is the lowest failing index and err its error. */
vc_status vc_fem_actuator_solve_many(const vc_fem_actuator_in *in, int n, int jobs,
                                     vc_fem_actuator_out *out, int *failed, vc_error *err);

/* ------------------------------------------------ stroke sweeps (fem_stroke.c)
 * The actuator solved at n coil positions x_m[] (increasing; in->geom.position is
 * ignored) on one sliding mesh (mesh/mesh.h vc_mesh_slide; docs/fem.md "Stroke
 * sweeps"): half and full models of one key. out[i] as vc_fem_actuator_solve's at x_m[i]
 * with in->skip honoured (a sweep that prints Kf and the forces skips the rest); the
 * mesh is the sliding one, so the figures differ from a re-meshed position's by the
 * discretisation error, not by a new mesh's noise. The same bits for any jobs. */
typedef struct {
    int jobs;   /* threads (0: every online core, vc_fem_jobs_auto) */
    int chains; /* blocks of positions solved one after the other from one cold start
                   each (the unit of parallel work; the results depend on it, not on
                   jobs); default 2 */
    int remesh; /* 1: the previous method, every position meshed and solved cold (also
                   what the quarter model and a row of keys get) */
    int window; /* positions sharing one sparsity pattern and its analysis (the band's
                   pairs over more positions fill the factor more); default 4 */
} vc_fem_stroke_opts;
void vc_fem_stroke_opts_default(vc_fem_stroke_opts *o);
typedef struct {
    int sliding;          /* 1: the sliding mesh was used, 0: re-meshed per position */
    int chains, triangles;/* chains run; the sliding mesh's base triangles */
    double min_angle_deg; /* smallest angle of the triangles the slide changed */
    double mesh_s;        /* meshing (once) */
    double wall_s;        /* the whole sweep */
    long count[VC_FEM_COUNTS]; /* the chains' Newton steps, factorisations, CG
                             iterations and analyses (vc_fem_solve_counts; not the seed's) */
} vc_fem_stroke_info;
vc_status vc_fem_stroke_solve(const vc_fem_actuator_in *in, const double *x_m, int n,
                              const vc_fem_stroke_opts *o, vc_fem_actuator_out *out,
                              vc_fem_stroke_info *info, vc_error *err);
/* Added for issue 25. The round stroke sweep on sliding meshes (fem_axi_stroke.c,
 * docs/fem.md "Stroke sweeps"): x_m increasing; groups of positions share a mesh (cut
 * at mid-clearance, the coil's column slid axially, re-meshed when the air under or
 * over the coil would change its height by more than 0.6 of it), a pattern's analysis
 * per o->window positions and warm starts; o->jobs threads over the groups (the same
 * bits for any jobs); o->remesh (or no room for the cuts): vc_fem_round_stroke.
 * info->chains is the number of meshes; out[i].mesh_s is 0. */
vc_status vc_fem_round_stroke_solve(const vc_design *d, const double *x_m, int n,
                                    int use_design_current, double current_A,
                                    const vc_fem_stroke_opts *o, vc_fem_round_out *out,
                                    vc_fem_stroke_info *info, vc_error *err);

/* The field map of a solved actuator into path (PLplot): |B| and the flux lines over the
 * layout's extent and a margin of air within the modelled part (g->symmetry), with the
 * region interfaces and the modelled boundary as an outline; title above. */
vc_status vc_fem_plot_field(const char *path, vc_fem_actuator *act, const vc_mesh_geom *g,
                            const char *title, vc_error *err);

/* Klippel's displacement limits (fem_klippel.c; W. Klippel, JAES 51 (2003) 307): X_Bl (Bl down to 82 % of its
 * value at sample i0), X_L (Le changed by 10 % from it; le may be NULL: NAN), the
 * symmetry point of Bl(x) at the sweep's largest excursion; NAN: not reached. n at most VC_FEM_KLIPPEL_MAX. */
enum { VC_FEM_KLIPPEL_MAX = 200 };
typedef struct {
    double X_Bl_lo_m, X_Bl_hi_m, X_L_lo_m, X_L_hi_m, x_sym_m;
} vc_fem_klippel;
void vc_fem_klippel_limits(const double *x, const double *bl, const double *le, int n, int i0,
                           vc_fem_klippel *k);
/* (1/2) i^2 dL/dx at every sample (centred differences, one-sided at the ends). */
void vc_fem_reluctance_force(const double *x, const double *L, const double *i_A, int n,
                             double *F);

/* The round field map (vc_fem_round_map_solve) as a PNG: |B| in shades, flux lines
 * (contours of 2 pi r A_phi), the pieces' outlines (`vcoil fem --plot`, the run's
 * fem_field.png). */
vc_status vc_fem_round_plot_map(const vc_fem_round_map *map, const char *path, const char *title,
                                vc_error *err);

/* The solved planar field as a VTU file (vc_mesh_write_vtu): |B| at the nodes and per
 * element, both named absB_T. */
vc_status vc_fem_write_vtu(vc_fem_actuator *act, const char *path, vc_error *err);

#endif
