/* mesh.h - actuator cross-section geometry, CGAL meshing and mesh I/O.
 *
 * Coordinates (docs/architecture.md, "Geometry"): x across the gap (x = 0 mid-gap), y vertical (y = 0 the
 * mid-plane between the upper and lower halves), metres. The full device is
 * mirrored to x < 0 and, with opposite magnetisation and current, to y < 0.
 * The planar depth (coil.length) is not part of the mesh.
 *
 * Two steps: vc_geom_build turns actuator dimensions into a planar straight-line
 * graph (PSLG) with region and boundary tags; vc_mesh_generate meshes a PSLG with
 * CGAL (mesh/cgal_mesher.cpp is the only C++ file). Both results are plain structs
 * owned by the caller and freed with their _free (NULL is fine). */
#ifndef VC_MESH_H
#define VC_MESH_H

#include "core/choices.h"
#include "core/design.h"
#include "core/error.h"

typedef enum { VC_SYMMETRY_LIST(VC_CHOICE_ENUM) } vc_symmetry; /* core/choices.h */
const char *vc_symmetry_str(vc_symmetry s);
/* Parse "quarter" | "half" | "full"; VC_ERR_INPUT otherwise. */
vc_status vc_symmetry_parse(const char *s, vc_symmetry *out);

typedef enum {
    VC_REGION_AIR = 0,    /* free space, including the gap air */
    VC_REGION_MAGNET = 1, /* linear recoil magnet, magnetised along mag_dir */
    VC_REGION_IRON = 2,   /* nonlinear B-H material */
    VC_REGION_COIL = 3    /* coil bundle, current along +z times current_sign */
} vc_region_kind;
const char *vc_region_kind_str(vc_region_kind k);

/* Boundary edge tags. Edges inside the domain carry no tag. */
typedef enum {
    VC_BND_NONE = 0,
    VC_BND_SYM_X = 1, /* the line x = 0 (flux-normal plane: natural Neumann) */
    VC_BND_SYM_Y = 2, /* the line y = 0 (Neumann for PM field, A = 0 for coil field) */
    VC_BND_FAR = 3    /* the outer boundary (Dirichlet A = 0 or open) */
} vc_boundary_tag;
const char *vc_boundary_tag_str(vc_boundary_tag t);

typedef struct {
    char name[32];           /* "air", "gap", "magnet_upper_right", "iron_right", "coil_upper", ... */
    vc_region_kind kind;
    double mag_dir[2];       /* unit magnetisation direction (magnets), else 0 */
    int current_sign;        /* +1 current along +z, -1 along -z (coils), else 0 */
    int piece;               /* iron piece / magnet / bundle index within its kind, from 0 */
    double h_max_m;          /* target edge length inside this region */
    double label_xy[2];      /* a point strictly inside the region (for tagging) */
} vc_region;

/* What the geometry builder needs (all metres). Filled from a design by the
 * caller. position: the coil's displacement along +y from the field's centre (the
 * magnets' mid-plane; the device adds coil.rest_offset to a position from rest). */
typedef struct {
    double coil_thickness, coil_height, coil_window, coil_clearance;
    double magnet_thickness, magnet_height, magnet_gap;
    double iron_thickness, iron_height;
    double position;
    vc_symmetry symmetry;
    int outer_circle;        /* 1: the far boundary is a circle (arc) of radius outer_radius
                                centred at the origin; 0: a rectangle */
    double outer_radius;     /* circle radius, or the half-size of the box */
    double h_gap;            /* edge length in the gap and coil (the field that matters) */
    double h_magnet, h_iron, h_air, h_far; /* edge lengths elsewhere; h_far on the outer boundary */
    double grading;          /* growth of the edge length with distance from the gap, >= 0 */
    /* Added after the first API draft. 0 or 1: one actuator (the names above).
     * N > 1 (up to VC_MESH_MAX_KEYS): N actuators side by side along x at a
     * pitch of one gap plus one magnet, neighbours sharing the magnet between
     * them (iron only behind the two outer magnets), all coils displaced by
     * `position`; x = 0 is the middle of the row. Regions are then named gap_k,
     * coil_upper_k, coil_lower_k (k = 0..N-1 from the left), magnet_upper_j,
     * magnet_lower_j, air_pocket_j (j = 0..N, the magnet columns from the
     * left), iron_right, iron_left. */
    int n_keys;
    /* Added for stroke sweeps (vc_mesh_slide below, docs/fem.md "Stroke sweeps"); 0 for
     * both: as above. gap_half_height_m > 0: the gap strip covers at least |y| <= it,
     * whatever the position. cut_half_height_m > 0 (one key, half or full model): an
     * internal segment in the clearance at x = +-vc_mesh_cut_x(g),
     * over |y| <= cut_half_height_m (below half the outer radius; through the strip's
     * ends into the air when taller than the strip), along which vc_mesh_slide cuts the
     * mesh; the gap's label point moves off it. */
    double gap_half_height_m, cut_half_height_m;
} vc_mesh_geom;
/* The sliding cut's |x| (one key): VC_MESH_CUT_FRAC of the clearance out from the coil's
 * face. Mid-clearance leaves the most room on both sides of the band (measured: the
 * Maxwell-stress force within 0.13 % of the Lorentz force over the default sweep at 0.5,
 * 0.20 % at 0.7, and 0.4 % against 0.6 % at size_scale 2). */
#define VC_MESH_CUT_FRAC 0.5
double vc_mesh_cut_x(const vc_mesh_geom *g);
#define VC_MESH_MAX_KEYS 16

/* A sensible default for the paper's device: 1 mm-scale sizes, quarter model. */
void vc_mesh_geom_default(vc_mesh_geom *g);

/* The geometry of a design (core/design.h): the bundle from the design's coil
 * (h_b, l_b as src/actuator sizes them), the magnet thickness D that fills the
 * key width, iron, fem.* mesh sizes and keys. position_m: coil displacement
 * along +y from the field's centre (not from rest: src/device/device.h
 * vc_device_mesh_geom adds coil.rest_offset); symmetry: a vc_symmetry, or -1 for
 * the design's fem.symmetry. The outer radius, when fem.outer_radius is auto, is 5 times the larger half-extent
 * of the device's layout (vc_mesh_layout_build). VC_ERR_INPUT when the design's
 * coil cannot be evaluated. */
vc_status vc_mesh_geom_from_design(const vc_design *d, double position_m, int symmetry,
                                   vc_mesh_geom *g, vc_error *err);

/* ---- the layout: every piece of the device, its rectangle, role and region.
 * The one place where positions are computed: vc_geom_build places its pieces
 * from it, and the FEM and the plots read it instead of re-deriving positions
 * or matching region names. */
typedef enum {
    VC_ROLE_AIR = 0,          /* the free space up to the outer boundary */
    VC_ROLE_GAP = 1,          /* key k's air strip between the magnet faces */
    VC_ROLE_COIL_UPPER = 2,   /* key k's upper bundle (current +z) */
    VC_ROLE_COIL_LOWER = 3,   /* key k's lower bundle (current -z) */
    VC_ROLE_MAGNET_UPPER = 4, /* column j's upper magnet (along +x) */
    VC_ROLE_MAGNET_LOWER = 5, /* column j's lower magnet (along -x) */
    VC_ROLE_IRON_RIGHT = 6,   /* the wall behind the last magnet column */
    VC_ROLE_IRON_LEFT = 7,    /* the wall behind the first magnet column */
    VC_ROLE_AIR_POCKET = 8    /* column j's air between its two magnets (none when magnet_gap = 0) */
} vc_region_role;
const char *vc_region_role_str(vc_region_role r);

typedef struct {
    vc_region_role role;
    int key;          /* gap and coils: key k (0..n_keys-1 from the left); magnets and
                         pockets: magnet column j (0..n_keys; column j lies left of gap j);
                         air and iron: -1 */
    double rect_m[4]; /* xmin, ymin, xmax, ymax of the whole piece in the full device,
                         before the symmetry cut (air: the outer boundary's box) */
    int region;       /* its index in the PSLG's and the mesh's region[] (vc_geom_build),
                         -1 where the symmetry leaves nothing of it */
} vc_layout_piece;

/* air + gaps + 2 bundles per key + 2 magnets per column + 2 walls + pockets */
#define VC_MESH_MAX_PIECES (1 + 3 * VC_MESH_MAX_KEYS + 3 * (VC_MESH_MAX_KEYS + 1) + 2)

typedef struct {
    int n_keys;                       /* >= 1 */
    double pitch_m;                   /* gap centre to gap centre: gap width + D */
    double key_x_m[VC_MESH_MAX_KEYS]; /* gap centres; the middle of an odd row is exactly 0 */
    double bundle_y_m;                /* mid-height of the upper bundle, coil displaced */
    double extent_m[4];               /* the device's bounding box (walls, magnets, both
                                         displaced bundles), full device */
    int n_regions;                    /* regions the symmetry keeps (= the PSLG's) */
    int n_pieces;                     /* every piece of the full device, in region order
                                         (those the symmetry drops in their place, with
                                         region -1) */
    vc_layout_piece piece[VC_MESH_MAX_PIECES];
} vc_mesh_layout;

/* The layout of g (its sizes are checked as vc_geom_build checks them; whether
 * the device fits the outer boundary is not). The kept pieces' regions count
 * up from 0 in list order, as vc_geom_build adds them, so they index the PSLG's
 * and the mesh's region[]. VC_ERR_INPUT with a message for bad sizes. */
vc_status vc_mesh_layout_build(const vc_mesh_geom *g, vc_mesh_layout *out, vc_error *err);
/* The piece with this role and key (key ignored for air and iron), or NULL. */
const vc_layout_piece *vc_mesh_layout_find(const vc_mesh_layout *l, vc_region_role role,
                                           int key);
/* Its region index, or -1 (absent, or cut away by the symmetry). */
int vc_mesh_layout_region(const vc_mesh_layout *l, vc_region_role role, int key);

typedef struct {
    int n_points;
    double *xy;              /* 2 * n_points */
    int n_segments;
    int *seg;                /* 2 * n_segments point indices */
    int *seg_tag;            /* vc_boundary_tag per segment (VC_BND_NONE for internal interfaces) */
    int n_regions;
    vc_region *region;
    /* Added after the first API draft (optional: zero / NULL = no grading, so a
     * hand-built, zero-initialised PSLG meshes with the region sizes alone).
     * The local edge bound is also limited to h0 + grading * distance from each
     * grading source; a source is an axis-aligned box (a point when min == max).
     * vc_geom_build puts the gap, coil and magnet corners here with h0 = h_gap,
     * and the device's bounding box with h0 = h_air. */
    double grading;
    int n_grade;
    double *grade;           /* 5 * n_grade: xmin, ymin, xmax, ymax, h0 */
    /* Added for round actuators (docs/round.md): 1 when x is the radius r >= 0
     * and y the axial z of an axisymmetric device (the axis x = 0 tagged
     * VC_BND_SYM_X); copied into the mesh. 0: planar. */
    int axisymmetric;
    /* Added for the sliding cut (vc_mesh_geom.cut_half_height_m), which splits the gap
     * strip in two: extra label points of regions in more than one piece, x, y and the
     * region index per point (0 / NULL: none). */
    int n_extra_labels;
    double *extra_label;     /* 3 * n_extra_labels */
} vc_pslg;

/* Regions, in this order, those the symmetry keeps: air, gap (the air strip
 * between the magnet faces over the magnets' and bundles' height), coil_upper,
 * coil_lower, magnet_upper_right, magnet_lower_right, magnet_upper_left,
 * magnet_lower_left, iron_right, iron_left, then air_pocket_right /
 * air_pocket_left (kind AIR: the air between the upper and lower magnet, closed
 * in by the gap strip, the magnets and the iron; absent when magnet_gap = 0).
 * Upper magnets point along +x, lower along -x; coil_upper has current sign +1,
 * coil_lower -1. A piece cut by x = 0 keeps its name. Segments on x = 0 are
 * VC_BND_SYM_X, on y = 0 VC_BND_SYM_Y (quarter), the outer boundary VC_BND_FAR
 * (a circle is a polyline of chords about h_far long, vertices on the axes).
 * grading = 0 turns grading off; the air is then meshed at h_air throughout
 * (with grading it is h_air next to the device, growing to h_far).
 * VC_ERR_INPUT with a message for bad sizes, a device outside the outer
 * boundary, iron not taller than the magnet gap, or a displaced coil in the
 * quarter model. *out is NULL on failure. */
vc_status vc_geom_build(const vc_mesh_geom *g, vc_pslg **out, vc_error *err);
void vc_pslg_free(vc_pslg **p);

/* ---- axisymmetric (r, z) geometry (mesh/geometry_round.c, docs/round.md).
 * The half-plane x = r >= 0, y = z, boxed by [0, r_far] x [-z_far, z_far]:
 * the axis r = 0 is tagged VC_BND_SYM_X, the other three sides VC_BND_FAR.
 * Pieces are rectangles or discs centred on the axis (half-discs in the
 * half-plane, a polyline of chords about h long with vertices on the axis);
 * they may touch one another and the axis but not overlap. */
typedef enum { VC_AXI_RECT = 0, VC_AXI_DISC = 1 } vc_axi_shape;
#define VC_AXI_MAX_PIECES 24
typedef struct {
    vc_axi_shape shape;
    double rect_m[4];  /* RECT: rmin, zmin, rmax, zmax; DISC: centre z in [1], radius in [2] */
    vc_region region;  /* name, kind, mag_dir, current_sign, piece, h_max_m (label is set here) */
} vc_axi_piece;
typedef struct {
    int n_pieces;
    vc_axi_piece piece[VC_AXI_MAX_PIECES];
    double r_far, z_far; /* the box */
    double h_air;        /* air next to the pieces */
    double h_far;        /* air at the box */
    double grading;      /* as vc_mesh_geom.grading (0: none) */
    /* Added for the open boundary (fem/fem_axi_open.c): 1 closes the domain
     * with the half-circle r^2 + z^2 = r_far^2 (chords about h_far long,
     * vertices on the circle, tagged VC_BND_FAR) instead of the box; z_far is
     * then unused. 0: the box. */
    int far_circle;
    /* Added for stroke sweeps (fem/fem_axi_stroke.c; 0: none): n_cuts (0..2) internal
     * segments r = cut_r_m[k], cut_z_m[0] <= z <= cut_z_m[1], in air, along which
     * vc_mesh_slide cuts the mesh; the edge length along them is cut_h_m. */
    int n_cuts;
    double cut_r_m[2], cut_z_m[2], cut_h_m;
} vc_axi_geom;
/* The round pieces of a design (round.*, docs/round.md), in this order and
 * so at regions 1.. of the PSLG: coil, magnet, pole (pole piece or core),
 * cup_bottom, cup_wall, then plate when round.plate_thickness > 0. */
enum {
    VC_AXI_COIL = 0, VC_AXI_MAGNET = 1, VC_AXI_POLE = 2, VC_AXI_CUP_BOTTOM = 3,
    VC_AXI_CUP_WALL = 4, VC_AXI_PLATE = 5
};
/* The (r, z) geometry of a round design with the coil displaced by position_m
 * along +z from rest (its centre on the gap's mid-height, *gap_z_m), the box
 * 5 times the device's larger extent, sizes from fem.* (h_gap in the coil).
 * gap_r_m (may be NULL): the gap's inner and outer radius. VC_ERR_INPUT when
 * the pieces do not fit (the coil must clear the pole and the outer face by
 * coil.clearance) or the design is not round. */
vc_status vc_mesh_axi_geom_from_design(const vc_design *d, double position_m, vc_axi_geom *g,
                                       double *gap_z_m, double gap_r_m[2], vc_error *err);

/* PSLG with axisymmetric = 1: region 0 "air", then the pieces in order.
 * VC_ERR_INPUT for a piece outside the box (or the far circle) or with r < 0,
 * a bad size, or a piece covering the box's corner (r_far, z_far) (the air's
 * label point; with far_circle a point just inside the circle at z = 0), or
 * two rectangles that overlap. */
vc_status vc_geom_axi_build(const vc_axi_geom *g, vc_pslg **out, vc_error *err);
/* A rectangular piece [r0, r1] x [z0, z1] (m) of region name, kind and edge length h. */
vc_axi_piece vc_axi_rect(const char *name, vc_region_kind kind, double h, double r0, double z0,
                         double r1, double z1);

typedef struct {
    double min_angle_bound_deg; /* Delaunay refinement bound (CGAL B = 0.125 ~ 20.7 deg) */
    double size_scale;          /* multiplies every region's h_max (density knob; 1 = as given) */
    int max_triangles;          /* refuse to produce more (guards runaway refinement) */
    int seed;                   /* 1 (the default): a planar PSLG is refined from a graded point
                                   set (cgal_mesher.cpp, docs/fem.md "Speed"); 0, and every
                                   axisymmetric PSLG: from the PSLG alone (the mesher before
                                   issue 25's speed work, the bench's old path) */
} vc_mesh_opts;
void vc_mesh_opts_default(vc_mesh_opts *o);

typedef struct {
    int n_nodes;
    double *xy;              /* 2 * n_nodes, metres */
    int n_tri;
    int *tri;                /* 3 * n_tri node indices, counter-clockwise */
    int *tri_region;         /* index into region[] per triangle */
    int n_edges;
    int *edge;               /* 2 * n_edges: boundary edges (tagged) */
    int *edge_tag;           /* vc_boundary_tag per edge */
    int n_regions;
    vc_region *region;       /* copied from the PSLG */
    double min_angle_deg;    /* smallest angle over all triangles */
    double mesh_s;           /* wall time spent meshing */
    int axisymmetric;        /* from the PSLG: x = r, y = z (fem/fem.h solves for A_phi) */
} vc_mesh;

/* Boundary edges are the constrained sub-edges lying on a tagged input segment,
 * oriented with their triangle on the left; nodes and triangles are numbered
 * along a Hilbert curve (neighbours in space are neighbours in memory).
 * VC_ERR_INPUT for a malformed PSLG or options, a region without label point
 * or two labels in one region, and more than max_triangles. */
vc_status vc_mesh_generate(const vc_pslg *p, const vc_mesh_opts *o, vc_mesh **out,
                           vc_error *err);
void vc_mesh_free(vc_mesh **m);

/* Added after the first API draft: vc_geom_build then vc_mesh_generate (the
 * PSLG is freed inside); mesh_s covers both. */
vc_status vc_mesh_build(const vc_mesh_geom *g, const vc_mesh_opts *o, vc_mesh **out,
                        vc_error *err);

/* Index of the region with this name, or -1. */
int vc_mesh_region_find(const vc_mesh *m, const char *name);
/* VC_ERR_INPUT unless the mesh has the layout's regions (count and kinds): a
 * mesh read from a file or built from another geometry is refused. */
vc_status vc_mesh_layout_check(const vc_mesh_layout *l, const vc_mesh *m, vc_error *err);

/* Gmsh format 2.2 ASCII: physical tags = region index + 1 for triangles,
 * 100 + boundary tag for boundary lines. Written atomically. */
vc_status vc_mesh_write_msh(const vc_mesh *m, const char *path, vc_error *err);
/* Read back what vc_mesh_write_msh wrote (regions get names region_<k>).
 * Regions are named from $PhysicalNames when present (else region_<k>), their
 * kind guessed from the name prefix (magnet*, iron*, coil*, else air); other
 * region fields are zero. Clockwise triangles are turned counter-clockwise;
 * lines with a physical tag other than 101..103 and other element types are
 * skipped. */
vc_status vc_mesh_read_msh(const char *path, vc_mesh **out, vc_error *err);
/* VTK XML unstructured grid; optional per-node and per-cell fields (may be NULL). */
vc_status vc_mesh_write_vtu(const vc_mesh *m, const char *path,
                            const char *node_field_name, const double *node_field,
                            const char *cell_field_name, const double *cell_field,
                            vc_error *err);

/* ---- the sliding mesh of a stroke sweep (mesh/mesh_slide.c, docs/fem.md "Stroke
 * sweeps"). A mesh generated with a cut (vc_mesh_geom.cut_half_height_m) at the rest
 * position is cut open along it into an inner column |x| < x_cut and the rest, joined
 * by a thin band of triangles. vc_mesh_slide_move displaces the column by dy (rigidly
 * for |y| <= y_rigid, falling linearly to 0 at the cut's ends |y| = y_cut) and zips the
 * band again: the nodes, the triangles outside the band and the regions never change
 * (the cut's copies are numbered after the base mesh's nodes, the band's triangles
 * after its triangles). */
typedef struct vc_mesh_slide vc_mesh_slide;
typedef struct {
    double x_cut_m;  /* the cut's |x| (the geometry's mid-clearance) */
    double y_rigid_m;/* the column moves rigidly up to this |y| (at least the coil's top) */
    double y_cut_m;  /* the cut's half-height (vc_mesh_geom.cut_half_height_m) */
    int n_cut;       /* 1 (half model, x >= 0) or 2 (full model, x = +-x_cut) */
    /* Added for the round model (fem/fem_axi_stroke.c); 0 for all: as above.
     * span = 1: the cut runs from y_cut_lo_m up to y_cut_m, the column moves rigidly
     * for y_rigid_lo_m <= y <= y_rigid_m, and with n_cut 2 the second cut is at
     * x = x_cut2_m (0 < x_cut2_m < x_cut_m; the column between the two cuts). */
    int span;
    double y_cut_lo_m, y_rigid_lo_m, x_cut2_m;
} vc_mesh_slide_opts;
/* VC_ERR_INPUT when the mesh has no such cut or the options are bad. The base mesh
 * is copied (it may be freed after). */
vc_status vc_mesh_slide_new(const vc_mesh *base, const vc_mesh_slide_opts *o,
                            vc_mesh_slide **out, vc_error *err);
/* Coordinates and band for a column displaced by dy from rest; VC_ERR_NUMERIC when a
 * triangle would fold (the displacement is too large for the cut's length). */
vc_status vc_mesh_slide_move(vc_mesh_slide *s, double dy, vc_error *err);
/* The working mesh (changed in place by every move). */
vc_mesh *vc_mesh_slide_mesh(vc_mesh_slide *s);
/* The smallest angle of the triangles the last move changed (the band, the column). */
double vc_mesh_slide_min_angle(const vc_mesh_slide *s);
/* Index of the first band triangle (the band's triangles are the last ones). */
int vc_mesh_slide_band_first(const vc_mesh_slide *s);
/* Every node pair (i < j, sorted, unique) joined by a band edge at any of the n
 * displacements dy[]: what a fixed sparsity pattern for the sweep must hold beyond the
 * base mesh's. *pairs is malloc'd (2 * *count ints); the slide is left as it was. */
vc_status vc_mesh_slide_pairs(vc_mesh_slide *s, const double *dy, int n, int **pairs, int *count,
                              vc_error *err);
void vc_mesh_slide_free(vc_mesh_slide **s);

/* Point location: a bucket grid built once per mesh. */
typedef struct vc_mesh_locator vc_mesh_locator;
vc_status vc_mesh_locator_new(const vc_mesh *m, vc_mesh_locator **out, vc_error *err);
/* The locator copies the triangles; the mesh may be freed before it.
 * Triangle containing (x, y) and its barycentric coordinates; -1 if outside
 * (points within 1e-12 in barycentric terms of a triangle count as inside;
 * bary may be NULL). */
int vc_mesh_locate(const vc_mesh_locator *loc, double x, double y, double bary[3]);
/* The mesh's nodes moved (its triangle count kept; a sliding band may re-connect):
 * the corners are recopied and the grid kept; a query then walks from its stale
 * cell to the same triangle and coordinates, bit for bit, a rebuilt locator would
 * give, or returns -2 when the walk cannot tell (it left the mesh or ran past its
 * cap): rebuild then. */
vc_status vc_mesh_locator_update(vc_mesh_locator *loc, const vc_mesh *m, vc_error *err);
/* vc_mesh_locate, the same answer, with the walk of a moved locator started from
 * triangle hint (e.g. the last query's answer: successive queries nearby walk a step
 * or none); a locator not moved, or hint < 0, uses its grid. */
int vc_mesh_locate_near(const vc_mesh_locator *loc, int hint, double x, double y,
                        double bary[3]);
void vc_mesh_locator_free(vc_mesh_locator **loc);

#endif
