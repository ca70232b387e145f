/* fem_int.h - internals shared by the fem/ files (not part of the public API). */
#ifndef VC_FEM_INT_H
#define VC_FEM_INT_H

#include "fem/fem.h"

#ifndef M_PI
#define M_PI VC_PI /* core/consts.h, through fem.h */
#endif

/* ------------------------------------------------ sparse SPD adapter (sparse_cholmod.c)
 * A symmetric matrix given by its upper triangle in compressed columns
 * (row <= col, rows sorted within each column, diagonal present). The pattern
 * is fixed at creation and analysed once; the caller writes values into
 * vc_fem_sparse_values() and calls factorize / solve as often as it likes. */
typedef struct vc_fem_sparse vc_fem_sparse;

vc_status vc_fem_sparse_new(int n, const int *colptr, const int *rowind, vc_fem_sparse **out,
                            vc_error *err);
void vc_fem_sparse_free(vc_fem_sparse **s);
double *vc_fem_sparse_values(vc_fem_sparse *s);
/* Numeric factorisation of the current values. VC_ERR_NUMERIC if not SPD. */
vc_status vc_fem_sparse_factorize(vc_fem_sparse *s, vc_error *err);
/* x = A_f^-1 b with the last factorisation (b and x may alias). */
vc_status vc_fem_sparse_solve(vc_fem_sparse *s, const double *b, double *x, vc_error *err);
/* y = A x with the current values. */
void vc_fem_sparse_matvec(const vc_fem_sparse *s, const double *x, double *y);
double vc_fem_sparse_analyse_s(const vc_fem_sparse *s);

/* ---------------------------------------------------------------- the engine */
struct vc_fem {
    const vc_mesh *mesh;
    vc_fem_region_props *props; /* n_regions */
    vc_fem_bc bc[4];            /* per vc_boundary_tag (index 0 unused) */
    int frozen;
    double b_override;          /* > 0: curves evaluated at this B^2, no derivative term
                                   (the secant first step of vc_fem_solve) */
    double *nu_frozen;          /* n_tri secant reluctivities when frozen */

    /* geometry per element: area and shape-function gradients */
    double *area;               /* n_tri */
    double *gx, *gy;            /* 3 * n_tri */
    /* axisymmetric meshes (fem_axi.c): area is the element's volume 2 pi r_c area,
     * gx holds d/dr + 1/(3 r_c) (the A/r term of B_z at the centroid), and gc
     * the 1/(3 r_c) added, per element (NULL for planar meshes) */
    double *gc;

    /* pattern (upper CSC over all nodes), scatter map and factor */
    int pattern_open;           /* the open boundary block is in the pattern */
    int *colptr, *rowind;
    int *scatter;               /* 9 * n_tri positions (i <= j entries used, else -1) */
    vc_fem_sparse *sp;
    int n_open;                 /* open-boundary nodes */
    int *open_node;             /* n_open node indices */
    double *open_K;             /* n_open^2 dense DtN block (H/m per node pair) */
    int *open_pos;              /* n_open^2 positions of (i <= j) entries, else -1 */
    int open_sig;               /* the cut conditions open_K was built for */

    unsigned char *fixed;       /* n_nodes: 1 for A = 0 nodes */
    int pinned;                 /* the node fixing the constant when no tag is Dirichlet, or -1 */
    int have_factor;            /* the CHOLMOD factor holds an SPD matrix of this set-up */

    double *A;                  /* n_nodes solution (NULL before a solve) */
    double *f_src;              /* n_nodes source vector of the last solve */
    double *r;                  /* n_nodes residual */
    double *work;               /* 6 * n_nodes scratch (Newton, CG) */
    /* point queries (fem_probe.c): mesh's locator, built on the first query */
    vc_mesh_locator *loc;
    int loc_hint, loc_line_hint; /* the last query's element, the last line's first:
                                  * a moved locator walks from them */
    /* node pairs the pattern holds beyond the triangles' (vc_fem_set_extra_pairs) */
    int n_extra;
    int *extra;                 /* 2 * n_extra, i <= j */
    /* the engine's solves so far (vc_fem_solve_counts) */
    long count[VC_FEM_COUNTS];
};

void vc_fem_mark_fixed(vc_fem *f);
/* Pattern (and analysis) if needed, buffers, fixed nodes, source vector. */
vc_status vc_fem_prepare(vc_fem *f, int *analyses, vc_error *err);
/* Residual r(A) (n_nodes) and, with want_J, the Jacobian into f->sp's values
 * (for tests: compare with finite differences through vc_fem_sparse_matvec). */
vc_status vc_fem_eval(vc_fem *f, const double *A, double *r, int want_J, vc_error *err);
vc_status vc_fem_pattern_build(vc_fem *f, vc_error *err);
/* Added for issue 25. x (n_nodes, caller's) solving J(A_op) x = f with the Jacobian at
 * A_op (the frozen secant matrix when frozen) and the engine's current sources as f:
 * conjugate gradients preconditioned by the kept factorisation to |f - J x| <= rtol |f|
 * within max_cg iterations (from x's values with warm, else from 0), else (or with no
 * factorisation kept) a fresh factorisation,
 * kept for the solves after it. After a converged Newton solve at A_op this is its
 * incremental step at the cost of a few CG iterations (fem_newton.c). */
vc_status vc_fem_jacobian_solve(vc_fem *f, const double *A_op, double *x, int warm, double rtol,
                                int max_cg, vc_error *err);
/* The open boundary's nodes and DtN block for the current cut conditions. */
vc_status vc_fem_open_build(vc_fem *f, vc_error *err);
/* open_K += w c c^T over the np open-boundary nodes: one exterior mode's rank-one
 * part of the Dirichlet-to-Neumann block (fem_open.c, fem_axi_open.c). */
static inline void vc_fem_open_rank1(vc_fem *f, int np, double w, const double *c)
{
    for (int p = 0; p < np; p++) {
        if (c[p] == 0.0)
            continue;
        double cp = w * c[p];
        double *row = f->open_K + (size_t)p * (size_t)np;
        for (int q = 0; q < np; q++)
            row[q] += cp * c[q];
    }
}

/* For the stroke sweep (fem_stroke.c, from fem_actuator.c): an actuator on the
 * caller's mesh (borrowed: it must outlive the actuator and keep in->geom's regions),
 * and one run with the coil at position_m (the layout rebuilt there; Newton starts from
 * the engine's last solution when it has one). The mesh may move between runs
 * (vc_fem_mesh_moved on vc_fem_actuator_engine). */
vc_status vc_fem_actuator_on_mesh(const vc_fem_actuator_in *in, vc_mesh *mesh,
                                  vc_fem_actuator **act, vc_error *err);
vc_status vc_fem_actuator_run_at(vc_fem_actuator *a, const vc_fem_actuator_in *in,
                                 double position_m, vc_fem_actuator_out *out, vc_error *err);

/* Added for issue 25: the chain walker both stroke sweeps share (fem_stroke.c). A chain
 * on the sliding mesh sl of engine f walks from its solved position k0 to i_end
 * (exclusive) in steps of dir: every `window` positions a new window, whose positions'
 * band pairs (at displacements x - x_ref, at most 64) widen f's pattern (one analysis
 * per window); at each position the kind's step, given the last two positions' carried
 * fields A1 (at x[i - dir]) and A2 (at x[i - 2 dir]; NULL at the first step), moves the
 * mesh, solves and leaves the field to carry on in next (n_nodes each). */
typedef struct {
    const double *x;
    double x_ref;
    int window;
    vc_mesh_slide *sl;
    vc_fem *f;
    vc_status (*step)(void *kind, int i, int dir, const double *A1, const double *A2,
                      double *next, vc_error *err);
    void *kind;
} vc_fem_walk;
/* The window from i towards i_end (its band pairs into f's pattern). */
vc_status vc_fem_walk_window(const vc_fem_walk *w, int i, int i_end, int dir, vc_error *err);
/* The walk from k0 (its carried field A0) to i_end; buf holds 3 n_nodes scratch values. */
vc_status vc_fem_walk_chain(const vc_fem_walk *w, int k0, int i_end, int dir, const double *A0,
                            double *buf, vc_error *err);

/* A round design's materials on f's regions (fem_axi_actuator.c): iron on the curve bh,
 * magnets of remanence br along their direction, coil current density J (A/m2). */
vc_status vc_fem_round_materials(vc_fem *f, const vc_design *d, const vc_fem_bh *bh, double br,
                                 double J, vc_error *err);
/* Added for round stroke sweeps (fem_axi_stroke.c). The design's B-H curve (files.iron,
 * a path, or data/materials/<iron.material>.csv); NULL with linear iron (iron.mu_r > 0).
 * vc_fem_round_solve reads it here too. */
vc_status vc_fem_round_bh_read(const vc_design *d, vc_fem_bh **bh, vc_error *err);
/* vc_fem_round_solve's three solves on f (its mesh the round geometry with coil piece
 * `coil` there, materials and boundaries set by this call and the caller) without
 * meshing. A_mag (n_nodes, may be NULL) receives the magnets-alone field; with warm that
 * Newton starts from A_mag's values (else from A = 0). out->mesh_s is 0. A stroke's
 * position: the sweep's refactor criterion, and the figures no stroke prints left out
 * (NaN: B_gap_center_T, B_iron_max_T, the magnets' reverse fields). */
vc_status vc_fem_round_run_on(vc_fem *f, const vc_design *d, const vc_fem_bh *bh,
                              const vc_axi_piece *coil, int use_design_current, double current_A,
                              double *A_mag, int warm, vc_fem_round_out *out, vc_error *err);
static inline int vc_fem_open_sig(const vc_fem *f)
{
    return 3 * (int)f->bc[VC_BND_SYM_X] + (int)f->bc[VC_BND_SYM_Y];
}

/* Axisymmetric set-up of a new engine (fem_axi.c): weights and the axis. */
vc_status vc_fem_axi_init(vc_fem *f, vc_error *err);
/* The open boundary of an axisymmetric model (fem_axi_open.c): the far
 * boundary a half-circle centred on the origin, ends on the axis. */
vc_status vc_fem_axi_open_build(vc_fem *f, vc_error *err);

/* Element B from the nodal A (Jin 4.2: B = curl A e_z). */
static inline void vc_fem_elem_B(const vc_fem *f, const double *A, int e, double B[2])
{
    const int *t = f->mesh->tri + 3 * e;
    const double *gx = f->gx + 3 * e, *gy = f->gy + 3 * e;
    double ax = gx[0] * A[t[0]] + gx[1] * A[t[1]] + gx[2] * A[t[2]];
    double ay = gy[0] * A[t[0]] + gy[1] * A[t[1]] + gy[2] * A[t[2]];
    B[0] = ay;
    B[1] = -ax;
}

/* The singular points of a region's outline (fem_post.c; vc_fem_region_peak_B):
 * *xy_out (2 * *n_out, malloc'd, caller frees). 0 when out of memory. */
int vc_fem_region_corners(const vc_mesh *m, int region, double **xy_out, int *n_out);

/* Reluctivity of element e at |B|^2 = b (frozen, linear, magnet or curve) and
 * d nu / d b (0 for linear). */
double vc_fem_elem_nu(const vc_fem *f, int e, double b, double *dnu_db);

#endif
