/* geometry.c - the actuator cross-section as a tagged planar straight-line graph. */
#include "mesh/mesh.h"

#include "core/consts.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/*
 * Method. Every piece of the device is an axis-aligned rectangle (coil bundles,
 * magnets, iron walls, the gap strip), clipped to the half-planes kept by the
 * symmetry (x >= 0 for half and quarter, y >= 0 for quarter). Their edges, the
 * symmetry axes and the outer boundary go into one list of segments; then the
 * list is made planar: every point lying on a segment splits it, and duplicate
 * segments (shared edges of touching pieces) are merged, keeping the strongest
 * tag (FAR > SYM_Y > SYM_X > NONE; a piece edge on an axis is an axis segment).
 * Pieces only touch or nest, never cross, so no intersection points are needed.
 *
 * Invariants of the result: point coordinates are unique (closer than eps are
 * one point), every segment joins two distinct points and contains no other
 * point, no segment appears twice, every region's label point is strictly
 * inside that region and in no other.
 *
 * Regions, in this order (only those the symmetry keeps): air, gap,
 * coil_upper, coil_lower, magnet_upper_right, magnet_lower_right,
 * magnet_upper_left, magnet_lower_left, iron_right, iron_left, then
 * air_pocket_right / air_pocket_left: the air between the upper and lower
 * magnet, enclosed by the gap strip, the two magnets and the iron wall, so it
 * is a connected component of its own and needs its own label point.
 *
 * Several keys (n_keys > 1): the gaps sit at x_k = (k - (N-1)/2) * pitch,
 * pitch = gap width + D; magnet column j lies between gaps j-1 and j (the two
 * outer ones against the iron). Shared coordinates are computed once from the
 * same expressions, so touching pieces meet exactly, and the half-integer
 * factors make the row exactly mirror-symmetric. With N = 1 the expressions
 * reduce to the single-actuator ones bit for bit.
 */

#define MAX_PTS 4096
#define MAX_SEGS 8192
#define MAX_REGIONS 128
#define MAX_GRADE 512

typedef struct {
    double x[MAX_PTS], y[MAX_PTS];
    int np;
    int sa[MAX_SEGS], sb[MAX_SEGS], st[MAX_SEGS];
    int ns;
    vc_region reg[MAX_REGIONS];
    int nr;
    double grade[5 * MAX_GRADE];
    int ng;
    double eps;
    int overflow;
    double xlabel[3 * 4]; /* extra label points (x, y, region) */
    int nxl;
    /* scratch for planarize (kept off the stack) */
    int ta[MAX_SEGS], tb[MAX_SEGS], tt[MAX_SEGS];
    double tpar[MAX_PTS];
    int tid[MAX_PTS];
} builder;

const char *vc_symmetry_str(vc_symmetry s)
{
    switch (s) {
    case VC_SYM_QUARTER: return "quarter";
    case VC_SYM_HALF: return "half";
    case VC_SYM_FULL: return "full";
    }
    return "unknown";
}

vc_status vc_symmetry_parse(const char *s, vc_symmetry *out)
{
    static const vc_symmetry all[] = {VC_SYM_QUARTER, VC_SYM_HALF, VC_SYM_FULL};
    for (int i = 0; s && i < 3; i++) {
        if (strcmp(s, vc_symmetry_str(all[i])) == 0) {
            *out = all[i];
            return VC_OK;
        }
    }
    return VC_ERR_INPUT;
}

const char *vc_region_kind_str(vc_region_kind k)
{
    switch (k) {
    case VC_REGION_AIR: return "air";
    case VC_REGION_MAGNET: return "magnet";
    case VC_REGION_IRON: return "iron";
    case VC_REGION_COIL: return "coil";
    }
    return "unknown";
}

const char *vc_boundary_tag_str(vc_boundary_tag t)
{
    switch (t) {
    case VC_BND_NONE: return "none";
    case VC_BND_SYM_X: return "sym_x";
    case VC_BND_SYM_Y: return "sym_y";
    case VC_BND_FAR: return "far";
    }
    return "unknown";
}

void vc_mesh_geom_default(vc_mesh_geom *g)
{
    memset(g, 0, sizeof *g);
    /* The paper's device (Table 1, section 2.5): l_b = 2.1 mm, h_b = 19.8 mm. */
    g->coil_thickness = 2.1e-3;
    g->coil_height = 19.8e-3;
    g->coil_window = 3e-3;
    g->coil_clearance = 1e-3;
    /* 14 mm key: D = (14 - 2.1 - 2 * 1) / 2 = 4.95 mm. */
    g->magnet_thickness = 4.95e-3;
    g->magnet_height = 20e-3;
    g->magnet_gap = 3e-3;
    g->iron_thickness = 12e-3;
    g->iron_height = 43e-3;
    g->position = 0.0;
    g->symmetry = VC_SYM_QUARTER;
    /* The device reaches x = 19 mm and y = 21.5 mm; 0.11 m is about 5x the larger
     * half-extent. A circle suits an open (Kelvin) boundary. */
    g->outer_circle = 1;
    g->outer_radius = 0.11;
    /* 0.25 mm gives about 4 elements across the 1 mm clearance and 8 across the
     * bundle; the magnets and iron carry smoother fields, the air less still. */
    g->h_gap = 0.25e-3;
    g->h_magnet = 0.5e-3;
    g->h_iron = 1e-3;
    g->h_air = 2e-3;
    g->h_far = 10e-3;
    /* 0.3: sizes grow by 30 % of the distance, i.e. neighbouring triangles differ
     * by well under the factor 2 Delaunay refinement handles without extra
     * slivers, while the far field still coarsens to h_far within ~3 cm. */
    g->grading = 0.3;
}

/* ---- builder ---------------------------------------------------------- */

static int add_point(builder *b, double x, double y)
{
    for (int i = 0; i < b->np; i++) {
        if (fabs(b->x[i] - x) <= b->eps && fabs(b->y[i] - y) <= b->eps)
            return i;
    }
    if (b->np >= MAX_PTS) {
        b->overflow = 1;
        return 0;
    }
    b->x[b->np] = x;
    b->y[b->np] = y;
    return b->np++;
}

static void add_seg(builder *b, double x0, double y0, double x1, double y1, int tag)
{
    int i = add_point(b, x0, y0), j = add_point(b, x1, y1);
    if (i == j)
        return;
    if (b->ns >= MAX_SEGS) {
        b->overflow = 1;
        return;
    }
    b->sa[b->ns] = i;
    b->sb[b->ns] = j;
    b->st[b->ns] = tag;
    b->ns++;
}

/* Rectangle [x0,x1] x [y0,y1] clipped to the kept half-planes; returns 0 when
 * nothing is left. Clipped edges land exactly on the axis (coordinate 0.0). */
static int clip_rect(vc_symmetry s, double *x0, double *y0, double *x1, double *y1)
{
    if (s != VC_SYM_FULL && *x0 < 0.0)
        *x0 = 0.0;
    if (s == VC_SYM_QUARTER && *y0 < 0.0)
        *y0 = 0.0;
    return *x1 > *x0 && *y1 > *y0;
}

static void add_rect_edges(builder *b, double x0, double y0, double x1, double y1)
{
    add_seg(b, x0, y0, x1, y0, VC_BND_NONE);
    add_seg(b, x1, y0, x1, y1, VC_BND_NONE);
    add_seg(b, x1, y1, x0, y1, VC_BND_NONE);
    add_seg(b, x0, y1, x0, y0, VC_BND_NONE);
}

static void add_grade(builder *b, double x0, double y0, double x1, double y1, double h0)
{
    if (b->ng >= MAX_GRADE) {
        b->overflow = 1;
        return;
    }
    double *q = b->grade + 5 * b->ng++;
    q[0] = x0;
    q[1] = y0;
    q[2] = x1;
    q[3] = y1;
    q[4] = h0;
}

static vc_region *add_region(builder *b, const char *name, vc_region_kind kind, int piece,
                             double h, double lx, double ly)
{
    if (b->nr >= MAX_REGIONS) {
        b->overflow = 1;
        return NULL;
    }
    vc_region *r = &b->reg[b->nr++];
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->kind = kind;
    r->piece = piece;
    r->h_max_m = h;
    r->label_xy[0] = lx;
    r->label_xy[1] = ly;
    return r;
}

/* A device piece: edges, optionally its corners as grading sources, a region
 * labelled at the centre of the clipped rectangle. */
static vc_region *add_piece(builder *b, vc_symmetry s, const char *name, vc_region_kind kind,
                            int piece, double h, double x0, double y0, double x1, double y1,
                            double grade_h0)
{
    if (!clip_rect(s, &x0, &y0, &x1, &y1))
        return NULL;
    add_rect_edges(b, x0, y0, x1, y1);
    if (grade_h0 > 0.0) {
        add_grade(b, x0, y0, x0, y0, grade_h0);
        add_grade(b, x1, y0, x1, y0, grade_h0);
        add_grade(b, x1, y1, x1, y1, grade_h0);
        add_grade(b, x0, y1, x0, y1, grade_h0);
    }
    return add_region(b, name, kind, piece, h, 0.5 * (x0 + x1), 0.5 * (y0 + y1));
}

/* Split every segment at the points lying on it, then merge duplicates. */
static void planarize(builder *b)
{
    int ns0 = b->ns;
    int *sa = b->ta, *sb = b->tb, *st = b->tt;
    double *tpar = b->tpar;
    int *tid = b->tid;
    int ns = 0;
    for (int s = 0; s < ns0; s++) {
        double ax = b->x[b->sa[s]], ay = b->y[b->sa[s]];
        double dx = b->x[b->sb[s]] - ax, dy = b->y[b->sb[s]] - ay;
        double len2 = dx * dx + dy * dy, len = sqrt(len2);
        /* parameters of the points strictly inside the segment, insertion-sorted */
        int nt = 0;
        for (int p = 0; p < b->np; p++) {
            if (p == b->sa[s] || p == b->sb[s])
                continue;
            double px = b->x[p] - ax, py = b->y[p] - ay;
            double cross = dx * py - dy * px;
            if (fabs(cross) > b->eps * len)
                continue;
            double t = (px * dx + py * dy) / len2;
            if (t * len <= b->eps || (1.0 - t) * len <= b->eps)
                continue;
            int k = nt++;
            while (k > 0 && tpar[k - 1] > t) {
                tpar[k] = tpar[k - 1];
                tid[k] = tid[k - 1];
                k--;
            }
            tpar[k] = t;
            tid[k] = p;
        }
        int prev = b->sa[s];
        for (int k = 0; k <= nt; k++) {
            int next = k < nt ? tid[k] : b->sb[s];
            if (ns >= MAX_SEGS) {
                b->overflow = 1;
                return;
            }
            sa[ns] = prev;
            sb[ns] = next;
            st[ns] = b->st[s];
            ns++;
            prev = next;
        }
    }
    /* merge duplicates (either orientation); quadratic but n is a few hundred */
    b->ns = 0;
    for (int s = 0; s < ns; s++) {
        int dup = -1;
        for (int q = 0; q < b->ns && dup < 0; q++) {
            if ((b->sa[q] == sa[s] && b->sb[q] == sb[s]) ||
                (b->sa[q] == sb[s] && b->sb[q] == sa[s]))
                dup = q;
        }
        if (dup >= 0) {
            if (st[s] > b->st[dup])
                b->st[dup] = st[s];
            continue;
        }
        b->sa[b->ns] = sa[s];
        b->sb[b->ns] = sb[s];
        b->st[b->ns] = st[s];
        b->ns++;
    }
}

/* Outer boundary and symmetry axes. */
static void add_outer(builder *b, const vc_mesh_geom *g)
{
    double R = g->outer_radius;
    vc_symmetry s = g->symmetry;
    if (!g->outer_circle) {
        double ylo = s == VC_SYM_QUARTER ? 0.0 : -R;
        double xlo = s == VC_SYM_FULL ? -R : 0.0;
        add_seg(b, xlo, ylo, R, ylo, s == VC_SYM_QUARTER ? VC_BND_SYM_Y : VC_BND_FAR);
        add_seg(b, R, ylo, R, R, VC_BND_FAR);
        add_seg(b, R, R, xlo, R, VC_BND_FAR);
        add_seg(b, xlo, R, xlo, ylo, s == VC_SYM_FULL ? VC_BND_FAR : VC_BND_SYM_X);
        return;
    }
    /* Quarter-circle arc in nq chords of length about h_far; the full circle
     * has 4 nq, so the axis points are vertices in every model. */
    const double pi = VC_PI;
    int nq = (int)ceil(0.5 * pi * R / g->h_far);
    if (nq < 4)
        nq = 4;
    if (nq > 1000)
        nq = 1000;
    int k0 = 0, k1 = nq; /* quarter: angles 0 .. pi/2 */
    if (s == VC_SYM_HALF)
        k0 = -nq;
    else if (s == VC_SYM_FULL)
        k1 = 4 * nq;
    double px = 0.0, py = 0.0;
    for (int k = k0; k <= k1; k++) {
        double x, y;
        int m = ((k % (4 * nq)) + 4 * nq) % (4 * nq);
        /* exact coordinates on the axes */
        if (m == 0) {
            x = R; y = 0.0;
        } else if (m == nq) {
            x = 0.0; y = R;
        } else if (m == 2 * nq) {
            x = -R; y = 0.0;
        } else if (m == 3 * nq) {
            x = 0.0; y = -R;
        } else {
            double a = 0.5 * pi * (double)k / (double)nq;
            x = R * cos(a);
            y = R * sin(a);
        }
        if (k > k0)
            add_seg(b, px, py, x, y, VC_BND_FAR);
        px = x;
        py = y;
    }
    if (s == VC_SYM_QUARTER) {
        add_seg(b, 0.0, 0.0, R, 0.0, VC_BND_SYM_Y);
        add_seg(b, 0.0, 0.0, 0.0, R, VC_BND_SYM_X);
    } else if (s == VC_SYM_HALF) {
        add_seg(b, 0.0, -R, 0.0, R, VC_BND_SYM_X);
    }
}

static vc_status check_inputs(const vc_mesh_geom *g, vc_error *err)
{
    struct {
        const char *name;
        double v;
    } pos[] = {
        {"coil thickness", g->coil_thickness}, {"coil height", g->coil_height},
        {"coil clearance", g->coil_clearance}, {"magnet thickness", g->magnet_thickness},
        {"magnet height", g->magnet_height},   {"iron thickness", g->iron_thickness},
        {"iron height", g->iron_height},       {"outer radius", g->outer_radius},
        {"h_gap", g->h_gap},                   {"h_magnet", g->h_magnet},
        {"h_iron", g->h_iron},                 {"h_air", g->h_air},
        {"h_far", g->h_far},
    };
    for (size_t i = 0; i < sizeof pos / sizeof pos[0]; i++) {
        if (!isfinite(pos[i].v) || pos[i].v <= 0.0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "geometry: %s must be positive and finite (got %g m)",
                                pos[i].name, pos[i].v);
    }
    if (!isfinite(g->coil_window) || g->coil_window < 0.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: coil window must be >= 0 (got %g m)", g->coil_window);
    if (!isfinite(g->magnet_gap) || g->magnet_gap < 0.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: magnet gap must be >= 0 (got %g m)", g->magnet_gap);
    if (!isfinite(g->grading) || g->grading < 0.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: grading must be >= 0 (got %g)", g->grading);
    if (!isfinite(g->position))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "geometry: position is not finite");
    if (g->symmetry != VC_SYM_QUARTER && g->symmetry != VC_SYM_HALF &&
        g->symmetry != VC_SYM_FULL)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "geometry: unknown symmetry %d",
                            (int)g->symmetry);
    if (g->symmetry == VC_SYM_QUARTER && g->position != 0.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: a displaced coil (position %g m) breaks the y = 0 "
                            "symmetry: use the half or full model",
                            g->position);
    if (g->n_keys < 0 || g->n_keys > VC_MESH_MAX_KEYS)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: number of keys %d out of range 0..%d", g->n_keys,
                            VC_MESH_MAX_KEYS);
    if (!(g->gap_half_height_m >= 0.0) || !(g->cut_half_height_m >= 0.0) ||
        !isfinite(g->gap_half_height_m) || !isfinite(g->cut_half_height_m))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: gap and cut half-heights must be >= 0 and finite");
    if (g->cut_half_height_m > 0.0 &&
        (g->n_keys > 1 || g->symmetry == VC_SYM_QUARTER ||
         !(g->cut_half_height_m < 0.5 * g->outer_radius)))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: a sliding cut needs one key, the half or full model and "
                            "a half-height (%g m) below half the outer radius (%g m)",
                            g->cut_half_height_m, g->outer_radius);
    if (g->iron_height <= g->magnet_gap)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: iron height (%g m) must exceed the magnet gap (%g m) "
                            "so that the wall backs the magnets",
                            g->iron_height, g->magnet_gap);
    return VC_OK;
}

/* ---- the layout ------------------------------------------------------- */

const char *vc_region_role_str(vc_region_role r)
{
    switch (r) {
    case VC_ROLE_AIR: return "air";
    case VC_ROLE_GAP: return "gap";
    case VC_ROLE_COIL_UPPER: return "coil_upper";
    case VC_ROLE_COIL_LOWER: return "coil_lower";
    case VC_ROLE_MAGNET_UPPER: return "magnet_upper";
    case VC_ROLE_MAGNET_LOWER: return "magnet_lower";
    case VC_ROLE_IRON_RIGHT: return "iron_right";
    case VC_ROLE_IRON_LEFT: return "iron_left";
    case VC_ROLE_AIR_POCKET: return "air_pocket";
    }
    return "unknown";
}

static void add_layout_piece(vc_mesh_layout *l, vc_symmetry s, vc_region_role role, int key,
                             double x0, double y0, double x1, double y1)
{
    vc_layout_piece *p = &l->piece[l->n_pieces++];
    p->role = role;
    p->key = key;
    p->rect_m[0] = x0;
    p->rect_m[1] = y0;
    p->rect_m[2] = x1;
    p->rect_m[3] = y1;
    p->region = clip_rect(s, &x0, &y0, &x1, &y1) || role == VC_ROLE_AIR ? l->n_regions++ : -1;
}

/* The pieces in region order (the historical one: air, gaps, bundles, magnets
 * with the right column first for one actuator, walls, pockets). */
static void layout_pieces(const vc_mesh_geom *g, vc_mesh_layout *l, const double *xm0,
                          const double *xm1)
{
    const vc_symmetry s = g->symmetry;
    const int nk = l->n_keys, multi = nk > 1;
    const double t = g->coil_thickness, pos = g->position, R = g->outer_radius;
    const double face = 0.5 * t + g->coil_clearance;
    const double ym0 = 0.5 * g->magnet_gap, ym1 = ym0 + g->magnet_height;
    const double yc0 = 0.5 * g->coil_window, yc1 = yc0 + g->coil_height;
    const double yi = 0.5 * g->iron_height;
    const double ygt = fmax(fmax(ym1, yc1 + pos), g->gap_half_height_m);
    const double ygb = fmin(fmin(-ym1, -yc1 + pos), -g->gap_half_height_m);
    add_layout_piece(l, s, VC_ROLE_AIR, -1, -R, -R, R, R);
    for (int k = 0; k < nk; k++)
        add_layout_piece(l, s, VC_ROLE_GAP, k, l->key_x_m[k] - face, ygb, l->key_x_m[k] + face,
                         ygt);
    for (int k = 0; k < nk; k++) {
        double xa = l->key_x_m[k] - 0.5 * t, xb = l->key_x_m[k] + 0.5 * t;
        add_layout_piece(l, s, VC_ROLE_COIL_UPPER, k, xa, yc0 + pos, xb, yc1 + pos);
        add_layout_piece(l, s, VC_ROLE_COIL_LOWER, k, xa, -yc1 + pos, xb, -yc0 + pos);
    }
    for (int n = 0; n < 2 * (nk + 1); n++) {
        int j = multi ? n / 2 : (n < 2 ? 1 : 0), lower = n % 2;
        add_layout_piece(l, s, lower ? VC_ROLE_MAGNET_LOWER : VC_ROLE_MAGNET_UPPER, j, xm0[j],
                         lower ? -ym1 : ym0, xm1[j], lower ? -ym0 : ym1);
    }
    add_layout_piece(l, s, VC_ROLE_IRON_RIGHT, -1, xm1[nk], -yi, xm1[nk] + g->iron_thickness, yi);
    add_layout_piece(l, s, VC_ROLE_IRON_LEFT, -1, xm0[0] - g->iron_thickness, -yi, xm0[0], yi);
    for (int n = 0; g->magnet_gap > 0.0 && n < nk + 1; n++) {
        int j = multi ? n : 1 - n;
        add_layout_piece(l, s, VC_ROLE_AIR_POCKET, j, xm0[j], -ym0, xm1[j], ym0);
    }
}

vc_status vc_mesh_layout_build(const vc_mesh_geom *g, vc_mesh_layout *l, vc_error *err)
{
    memset(l, 0, sizeof *l);
    vc_status st = check_inputs(g, err);
    if (st != VC_OK)
        return st;
    const int nk = g->n_keys > 1 ? g->n_keys : 1;
    const double D = g->magnet_thickness, pos = g->position;
    const double face = 0.5 * g->coil_thickness + g->coil_clearance; /* magnet face from the gap centre */
    l->n_keys = nk;
    l->pitch_m = 2.0 * face + D;
    /* (k - (nk - 1) / 2) is a half-integer, so the row is exactly mirror-symmetric
     * and the single gap sits at x = 0 */
    for (int k = 0; k < nk; k++)
        l->key_x_m[k] = ((double)k - 0.5 * (double)(nk - 1)) * l->pitch_m;
    /* magnet column j spans [xm0[j], xm1[j]]: the outer ones backed by iron, the
     * inner ones shared by the gaps on either side */
    double xm0[VC_MESH_MAX_KEYS + 1], xm1[VC_MESH_MAX_KEYS + 1];
    xm0[0] = (l->key_x_m[0] - face) - D;
    xm1[0] = l->key_x_m[0] - face;
    for (int j = 1; j < nk; j++) {
        xm0[j] = l->key_x_m[j - 1] + face;
        xm1[j] = l->key_x_m[j] - face;
    }
    xm0[nk] = l->key_x_m[nk - 1] + face;
    xm1[nk] = l->key_x_m[nk - 1] + face + D;
    l->bundle_y_m = 0.5 * g->coil_window + 0.5 * g->coil_height + pos;
    const double ym1 = 0.5 * g->magnet_gap + g->magnet_height;
    const double yc1 = 0.5 * g->coil_window + g->coil_height;
    const double yi = 0.5 * g->iron_height;
    /* the gap strip covers the magnets and both (displaced) bundles */
    const double ygt = fmax(fmax(ym1, yc1 + pos), g->gap_half_height_m);
    const double ygb = fmin(fmin(-ym1, -yc1 + pos), -g->gap_half_height_m);
    const double xi1 = xm1[nk] + g->iron_thickness;
    l->extent_m[0] = -xi1;
    l->extent_m[1] = fmin(ygb, -yi);
    l->extent_m[2] = xi1;
    l->extent_m[3] = fmax(ygt, yi);
    layout_pieces(g, l, xm0, xm1);
    return VC_OK;
}

const vc_layout_piece *vc_mesh_layout_find(const vc_mesh_layout *l, vc_region_role role, int key)
{
    int any_key = role == VC_ROLE_AIR || role == VC_ROLE_IRON_LEFT || role == VC_ROLE_IRON_RIGHT;
    for (int i = 0; l && i < l->n_pieces; i++)
        if (l->piece[i].role == role && (any_key || l->piece[i].key == key))
            return &l->piece[i];
    return NULL;
}

int vc_mesh_layout_region(const vc_mesh_layout *l, vc_region_role role, int key)
{
    const vc_layout_piece *p = vc_mesh_layout_find(l, role, key);
    return p ? p->region : -1;
}

static vc_region_kind role_kind(vc_region_role r)
{
    switch (r) {
    case VC_ROLE_COIL_UPPER:
    case VC_ROLE_COIL_LOWER: return VC_REGION_COIL;
    case VC_ROLE_MAGNET_UPPER:
    case VC_ROLE_MAGNET_LOWER: return VC_REGION_MAGNET;
    case VC_ROLE_IRON_RIGHT:
    case VC_ROLE_IRON_LEFT: return VC_REGION_IRON;
    default: return VC_REGION_AIR;
    }
}

vc_status vc_mesh_layout_check(const vc_mesh_layout *l, const vc_mesh *m, vc_error *err)
{
    if (m->n_regions != l->n_regions)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "mesh: %d regions where the layout has %d (not this geometry's mesh)",
                            m->n_regions, l->n_regions);
    for (int i = 0; i < l->n_pieces; i++) {
        const vc_layout_piece *p = &l->piece[i];
        if (p->region >= 0 && m->region[p->region].kind != role_kind(p->role))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: region %d is %s where the layout has a %s", p->region,
                                vc_region_kind_str(m->region[p->region].kind),
                                vc_region_role_str(p->role));
    }
    return VC_OK;
}

/* ---- the PSLG from the layout ------------------------------------------ */

static void piece_name(const vc_mesh_layout *l, const vc_layout_piece *p, char *s, size_t n)
{
    const int multi = l->n_keys > 1;
    const char *ul = p->role == VC_ROLE_COIL_LOWER || p->role == VC_ROLE_MAGNET_LOWER ? "lower"
                                                                                      : "upper";
    switch (p->role) {
    case VC_ROLE_GAP:
        if (multi)
            snprintf(s, n, "gap_%d", p->key);
        else
            snprintf(s, n, "gap");
        break;
    case VC_ROLE_COIL_UPPER:
    case VC_ROLE_COIL_LOWER:
        if (multi)
            snprintf(s, n, "coil_%s_%d", ul, p->key);
        else
            snprintf(s, n, "coil_%s", ul);
        break;
    case VC_ROLE_MAGNET_UPPER:
    case VC_ROLE_MAGNET_LOWER:
        if (multi)
            snprintf(s, n, "magnet_%s_%d", ul, p->key);
        else
            snprintf(s, n, "magnet_%s_%s", ul, p->key ? "right" : "left");
        break;
    case VC_ROLE_AIR_POCKET:
        if (multi)
            snprintf(s, n, "air_pocket_%d", p->key);
        else
            snprintf(s, n, "air_pocket_%s", p->key ? "right" : "left");
        break;
    default:
        snprintf(s, n, "%s", vc_region_role_str(p->role));
        break;
    }
}

static void add_corner_grades(builder *b, double x0, double y0, double x1, double y1, double h0)
{
    add_grade(b, x0, y0, x0, y0, h0);
    add_grade(b, x1, y0, x1, y0, h0);
    add_grade(b, x1, y1, x1, y1, h0);
    add_grade(b, x0, y1, x0, y1, h0);
}

/* One layout piece into the builder: its edges, grading corners and region
 * (label point, size, attributes). n: its index within its kind. */
static void add_layout_region(builder *b, const vc_mesh_geom *g, const vc_mesh_layout *l,
                              const vc_layout_piece *p, int n)
{
    const vc_symmetry sym = g->symmetry;
    const int grade = g->grading > 0.0, nk = l->n_keys;
    const double hg = grade ? g->h_gap : 0.0, t = g->coil_thickness;
    double x0 = p->rect_m[0], y0 = p->rect_m[1], x1 = p->rect_m[2], y1 = p->rect_m[3];
    char name[32];
    piece_name(l, p, name, sizeof name);
    vc_region *r;
    switch (p->role) {
    case VC_ROLE_AIR: {
        /* label halfway between the iron back and the outer boundary */
        double xi1 = l->extent_m[2], m = g->outer_radius - xi1;
        add_region(b, name, VC_REGION_AIR, 0, grade ? g->h_far : g->h_air, xi1 + 0.5 * m,
                   sym == VC_SYM_QUARTER ? 0.25 * m : 0.0);
        break;
    }
    case VC_ROLE_GAP: /* label between the bundle side and the magnet face */
        clip_rect(sym, &x0, &y0, &x1, &y1);
        add_rect_edges(b, x0, y0, x1, y1);
        /* with a sliding cut the label moves between the cut and the magnet face */
        add_region(b, name, VC_REGION_AIR, 1 + n, g->h_gap,
                   l->key_x_m[p->key] + 0.5 * t +
                       (g->cut_half_height_m > 0.0 ? 0.5 * (1.0 + VC_MESH_CUT_FRAC) : 0.5) *
                           g->coil_clearance,
                   0.5 * (y0 + y1));
        if (grade)
            add_corner_grades(b, x0, y0, x1, y1, hg);
        break;
    case VC_ROLE_COIL_UPPER:
    case VC_ROLE_COIL_LOWER: {
        int lower = p->role == VC_ROLE_COIL_LOWER;
        r = add_piece(b, sym, name, VC_REGION_COIL, 2 * p->key + lower, g->h_gap, x0, y0, x1, y1,
                      hg);
        if (r) {
            r->current_sign = lower ? -1 : 1;
            r->label_xy[0] = l->key_x_m[p->key] + 0.25 * t; /* off the x = 0 axis in every model */
        }
        break;
    }
    case VC_ROLE_MAGNET_UPPER:
    case VC_ROLE_MAGNET_LOWER:
        r = add_piece(b, sym, name, VC_REGION_MAGNET, n, g->h_magnet, x0, y0, x1, y1, hg);
        if (r)
            r->mag_dir[0] = p->role == VC_ROLE_MAGNET_LOWER ? -1.0 : 1.0;
        break;
    case VC_ROLE_IRON_RIGHT:
    case VC_ROLE_IRON_LEFT:
        add_piece(b, sym, name, VC_REGION_IRON, n, g->h_iron, x0, y0, x1, y1, 0.0);
        break;
    case VC_ROLE_AIR_POCKET: /* bounded by pieces already added */
        clip_rect(sym, &x0, &y0, &x1, &y1);
        add_region(b, name, VC_REGION_AIR, 1 + nk + n, g->h_magnet, 0.5 * (x0 + x1),
                   0.5 * (y0 + y1));
        break;
    }
}

static vc_status check_fits(const vc_mesh_geom *g, const vc_mesh_layout *l, vc_error *err)
{
    const double xi1 = l->extent_m[2], ybot = l->extent_m[1], ytop = l->extent_m[3];
    const double R = g->outer_radius;
    int inside;
    if (g->outer_circle)
        inside = hypot(xi1, fmax(ytop, -ybot)) < R;
    else
        inside = xi1 < R && ytop < R && -ybot < R;
    if (!inside)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "geometry: the device (x up to %g m, y from %g to %g m) does not fit "
                            "inside the outer boundary (%s of %s %g m)",
                            xi1, ybot, ytop, g->outer_circle ? "circle" : "box",
                            g->outer_circle ? "radius" : "half-size", R);
    return VC_OK;
}

double vc_mesh_cut_x(const vc_mesh_geom *g)
{
    return 0.5 * g->coil_thickness + VC_MESH_CUT_FRAC * g->coil_clearance;
}

/* The sliding cut of a stroke sweep (vc_mesh_geom.cut_half_height_m): a segment at
 * mid-clearance, one per side the symmetry keeps, split where it crosses the gap
 * strip's top and bottom edges (planarize then splits those edges there too). */
static void add_cut(builder *b, const vc_mesh_geom *g, const vc_mesh_layout *l)
{
    double yc = g->cut_half_height_m, xs = vc_mesh_cut_x(g);
    const vc_layout_piece *gap = vc_mesh_layout_find(l, VC_ROLE_GAP, 0);
    if (!(yc > 0.0) || !gap)
        return;
    double y[4] = {-yc, gap->rect_m[1], gap->rect_m[3], yc};
    for (int side = 0; side < (g->symmetry == VC_SYM_FULL ? 2 : 1); side++) {
        double x = side ? -xs : xs;
        /* the gap's edge length along the whole cut, so the band's two sides keep
         * alike spacings wherever the column slides them past each other */
        if (g->grading > 0.0)
            add_grade(b, x, -yc, x, yc, g->h_gap);
        /* a cut through the strip's ends splits it: the inner piece (the first cut's
         * label, between the coil and the cut) and, in the full model, the left outer
         * piece (the second's, mirroring the region's own label) need labels */
        if (yc > gap->rect_m[3] && b->nxl < 4) {
            b->xlabel[3 * b->nxl] = side ? -(0.5 * g->coil_thickness +
                                             0.5 * (1.0 + VC_MESH_CUT_FRAC) * g->coil_clearance)
                                         : 0.5 * (xs + 0.5 * g->coil_thickness);
            b->xlabel[3 * b->nxl + 1] = 0.5 * (gap->rect_m[1] + gap->rect_m[3]);
            b->xlabel[3 * b->nxl + 2] = gap->region;
            b->nxl++;
        }
        for (int k = 0; k < 3; k++)
            if (yc > gap->rect_m[3] || k == 1) /* inside the strip: one segment */
                add_seg(b, x, yc > gap->rect_m[3] ? y[k] : -yc, x,
                        yc > gap->rect_m[3] ? y[k + 1] : yc, VC_BND_NONE);
    }
}

/* The builder's lists as a caller-owned PSLG. */
static vc_status export_pslg(const builder *b, double grading, vc_pslg **out, vc_error *err)
{
    vc_pslg *p = calloc(1, sizeof *p);
    if (!p)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "geometry: out of memory");
    p->xy = malloc(sizeof(double) * 2 * (size_t)b->np);
    p->seg = malloc(sizeof(int) * 2 * (size_t)b->ns);
    p->seg_tag = malloc(sizeof(int) * (size_t)b->ns);
    p->region = malloc(sizeof(vc_region) * (size_t)b->nr);
    p->grade = b->ng ? malloc(sizeof(double) * 5 * (size_t)b->ng) : NULL;
    p->extra_label = b->nxl ? malloc(sizeof(double) * 3 * (size_t)b->nxl) : NULL;
    if (!p->xy || !p->seg || !p->seg_tag || !p->region || (b->ng && !p->grade) ||
        (b->nxl && !p->extra_label)) {
        vc_pslg_free(&p);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "geometry: out of memory");
    }
    p->n_points = b->np;
    for (int i = 0; i < b->np; i++) {
        p->xy[2 * i] = b->x[i];
        p->xy[2 * i + 1] = b->y[i];
    }
    p->n_segments = b->ns;
    for (int i = 0; i < b->ns; i++) {
        p->seg[2 * i] = b->sa[i];
        p->seg[2 * i + 1] = b->sb[i];
        p->seg_tag[i] = b->st[i];
    }
    p->n_regions = b->nr;
    memcpy(p->region, b->reg, sizeof(vc_region) * (size_t)b->nr);
    p->n_extra_labels = b->nxl;
    if (b->nxl)
        memcpy(p->extra_label, b->xlabel, sizeof(double) * 3 * (size_t)b->nxl);
    p->grading = grading;
    p->n_grade = b->ng;
    if (b->ng)
        memcpy(p->grade, b->grade, sizeof(double) * 5 * (size_t)b->ng);
    *out = p;
    return VC_OK;
}

vc_status vc_geom_build(const vc_mesh_geom *g, vc_pslg **out, vc_error *err)
{
    *out = NULL;
    vc_mesh_layout *l = malloc(sizeof *l);
    builder *b = calloc(1, sizeof *b);
    vc_status st = VC_OK;
    if (!l || !b) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "geometry: out of memory");
        goto done;
    }
    if ((st = vc_mesh_layout_build(g, l, err)) != VC_OK || (st = check_fits(g, l, err)) != VC_OK)
        goto done;
    b->eps = 1e-12 * g->outer_radius;
    int n_magnet = 0, n_pocket = 0; /* pieces so far, kept or not (vc_region.piece) */
    for (int i = 0; i < l->n_pieces; i++) {
        const vc_layout_piece *p = &l->piece[i];
        int n = p->role == VC_ROLE_GAP ? p->key
                : p->role == VC_ROLE_AIR_POCKET ? n_pocket++
                : role_kind(p->role) == VC_REGION_MAGNET ? n_magnet++
                : p->role == VC_ROLE_IRON_LEFT;
        if (p->region >= 0)
            add_layout_region(b, g, l, p, n);
    }
    if (g->grading > 0.0) {
        double x0 = l->extent_m[0], y0 = l->extent_m[1], x1 = l->extent_m[2], y1 = l->extent_m[3];
        clip_rect(g->symmetry, &x0, &y0, &x1, &y1);
        add_grade(b, x0, y0, x1, y1, g->h_air);
    }
    add_cut(b, g, l);
    add_outer(b, g);
    if (!b->overflow)
        planarize(b);
    if (b->overflow)
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                          "geometry: too many points or segments (h_far %g m too small for "
                          "outer radius %g m?)",
                          g->h_far, g->outer_radius);
    else if (b->nr != l->n_regions)
        st = vc_error_set(err, VC_ERR_INTERNAL, NULL, 0,
                          "geometry: %d regions built where the layout has %d", b->nr,
                          l->n_regions);
    else
        st = export_pslg(b, g->grading > 0.0 ? g->grading : 0.0, out, err);
done:
    free(b);
    free(l);
    return st;
}

void vc_pslg_free(vc_pslg **p)
{
    if (!p || !*p)
        return;
    free((*p)->xy);
    free((*p)->seg);
    free((*p)->seg_tag);
    free((*p)->region);
    free((*p)->grade);
    free((*p)->extra_label);
    free(*p);
    *p = NULL;
}
