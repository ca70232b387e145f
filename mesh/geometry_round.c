/* geometry_round.c - the (r, z) half-plane PSLG of an axisymmetric device.
 *
 * Pieces (rectangles, discs on the axis) become closed outlines; the box
 * [0, r_far] x [-z_far, z_far] (or the half-circle of radius r_far for the
 * open boundary) closes the domain with the axis r = 0 as a tagged boundary (docs/round.md, "Geometry"). Outlines that touch share
 * points: every segment is split at the points lying on it and duplicates are
 * merged, so the mesher sees a planar graph. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/consts.h"
#include "mesh/mesh.h"

#define AXI_MAX_PTS 4096

typedef struct {
    int np, ns, nr, ng, overflow;
    double eps;
    double xy[2 * AXI_MAX_PTS];
    int sa[2 * AXI_MAX_PTS], sb[2 * AXI_MAX_PTS], st[2 * AXI_MAX_PTS];
    vc_region reg[VC_AXI_MAX_PIECES + 1];
    double grade[5 * (4 * VC_AXI_MAX_PIECES + 1)];
} axi_builder;

static int pt(axi_builder *b, double x, double y)
{
    for (int i = 0; i < b->np; i++)
        if (fabs(b->xy[2 * i] - x) <= b->eps && fabs(b->xy[2 * i + 1] - y) <= b->eps)
            return i;
    if (b->np >= AXI_MAX_PTS) {
        b->overflow = 1;
        return 0;
    }
    b->xy[2 * b->np] = x;
    b->xy[2 * b->np + 1] = y;
    return b->np++;
}

static void seg(axi_builder *b, double x0, double y0, double x1, double y1, int tag)
{
    int i = pt(b, x0, y0), j = pt(b, x1, y1);
    if (i == j)
        return;
    if (b->ns >= 2 * AXI_MAX_PTS) {
        b->overflow = 1;
        return;
    }
    b->sa[b->ns] = i;
    b->sb[b->ns] = j;
    b->st[b->ns++] = tag;
}

static void grade(axi_builder *b, double x0, double y0, double x1, double y1, double h0)
{
    if (b->ng >= 4 * VC_AXI_MAX_PIECES + 1) {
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

/* Tag of an outline segment: on the axis it is the axis boundary. */
static int axis_tag(const axi_builder *b, double x0, double x1)
{
    return fabs(x0) <= b->eps && fabs(x1) <= b->eps ? VC_BND_SYM_X : VC_BND_NONE;
}

static double dmin(double a, double b)
{
    return a < b ? a : b;
}

typedef struct {
    double t;
    int p;
} split_pt;

static int cmp_split(const void *a, const void *b)
{
    double x = ((const split_pt *)a)->t, y = ((const split_pt *)b)->t;
    return (x > y) - (x < y);
}

/* Split every segment at the points on it (outlines touching along an edge),
 * then drop duplicates, keeping a boundary tag over none. */
static void planarize(axi_builder *b)
{
    static const int cap = 2 * AXI_MAX_PTS;
    int ns0 = b->ns;
    int *sa = malloc((size_t)cap * sizeof *sa), *sb = malloc((size_t)cap * sizeof *sb);
    int *stg = malloc((size_t)cap * sizeof *stg);
    split_pt *sp = malloc((size_t)b->np * sizeof *sp);
    if (!sa || !sb || !stg || !sp) {
        b->overflow = 2;
        goto done;
    }
    int n = 0;
    for (int s = 0; s < ns0; s++) {
        const double *p0 = b->xy + 2 * b->sa[s], *p1 = b->xy + 2 * b->sb[s];
        double dx = p1[0] - p0[0], dy = p1[1] - p0[1], L2 = dx * dx + dy * dy;
        int k = 0;
        sp[k++] = (split_pt){0.0, b->sa[s]};
        sp[k++] = (split_pt){1.0, b->sb[s]};
        for (int i = 0; i < b->np; i++) {
            if (i == b->sa[s] || i == b->sb[s])
                continue;
            double qx = b->xy[2 * i] - p0[0], qy = b->xy[2 * i + 1] - p0[1];
            double t = (qx * dx + qy * dy) / L2;
            double cross = fabs(qx * dy - qy * dx) / sqrt(L2);
            if (t > 0.0 && t < 1.0 && cross <= b->eps)
                sp[k++] = (split_pt){t, i};
        }
        qsort(sp, (size_t)k, sizeof *sp, cmp_split);
        for (int j = 0; j + 1 < k; j++) {
            if (n >= cap) {
                b->overflow = 1;
                goto done;
            }
            int a = sp[j].p, c = sp[j + 1].p;
            int dup = -1;
            for (int q = 0; q < n && dup < 0; q++)
                if ((sa[q] == a && sb[q] == c) || (sa[q] == c && sb[q] == a))
                    dup = q;
            if (dup >= 0) {
                if (b->st[s] != VC_BND_NONE)
                    stg[dup] = b->st[s];
                continue;
            }
            sa[n] = a;
            sb[n] = c;
            stg[n++] = b->st[s];
        }
    }
    memcpy(b->sa, sa, (size_t)n * sizeof *sa);
    memcpy(b->sb, sb, (size_t)n * sizeof *sb);
    memcpy(b->st, stg, (size_t)n * sizeof *stg);
    b->ns = n;
done:
    free(sa);
    free(sb);
    free(stg);
    free(sp);
}

static vc_status add_pieces(axi_builder *b, const vc_axi_geom *g, vc_error *err)
{
    for (int k = 0; k < g->n_pieces; k++) {
        const vc_axi_piece *p = &g->piece[k];
        const double *q = p->rect_m;
        double h = p->region.h_max_m;
        if (!(h > 0.0) || !isfinite(h))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "round geometry: piece %s: h %g",
                                p->region.name, h);
        vc_region *r = &b->reg[b->nr++];
        *r = p->region;
        if (p->shape == VC_AXI_RECT) {
            if (!(q[0] >= 0.0 && q[2] > q[0] && q[3] > q[1] && q[2] <= g->r_far &&
                  q[1] >= -g->z_far && q[3] <= g->z_far))
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "round geometry: piece %s [%g, %g] x [%g, %g] m is empty, "
                                    "at r < 0 or outside the box",
                                    p->region.name, q[0], q[2], q[1], q[3]);
            seg(b, q[0], q[1], q[2], q[1], VC_BND_NONE);
            seg(b, q[2], q[1], q[2], q[3], VC_BND_NONE);
            seg(b, q[2], q[3], q[0], q[3], VC_BND_NONE);
            seg(b, q[0], q[3], q[0], q[1], axis_tag(b, q[0], q[0]));
            double cr[4][2] = {{q[0], q[1]}, {q[2], q[1]}, {q[2], q[3]}, {q[0], q[3]}};
            for (int c = 0; c < 4; c++)
                grade(b, cr[c][0], cr[c][1], cr[c][0], cr[c][1], h);
            r->label_xy[0] = 0.5 * (q[0] + q[2]);
            r->label_xy[1] = 0.5 * (q[1] + q[3]);
        } else if (p->shape == VC_AXI_DISC) {
            double zc = q[1], R = q[2];
            if (!(R > 0.0 && R <= g->r_far && zc - R >= -g->z_far && zc + R <= g->z_far))
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "round geometry: disc %s (radius %g m at z = %g m) is "
                                    "empty or outside the box",
                                    p->region.name, R, zc);
            int nc = (int)ceil(VC_PI * R / h);
            if (nc < 4)
                nc = 4;
            if (nc > 1000)
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "round geometry: disc %s needs %d chords (h too small)",
                                    p->region.name, nc);
            for (int c = 0; c < nc; c++) {
                double t0 = -0.5 * VC_PI + VC_PI * c / nc, t1 = -0.5 * VC_PI + VC_PI * (c + 1) / nc;
                double x0 = c == 0 ? 0.0 : R * cos(t0), x1 = c + 1 == nc ? 0.0 : R * cos(t1);
                seg(b, x0, zc + R * sin(t0), x1, zc + R * sin(t1), VC_BND_NONE);
            }
            seg(b, 0.0, zc + R, 0.0, zc - R, VC_BND_SYM_X);
            grade(b, 0.0, zc - R, R, zc + R, h);
            r->label_xy[0] = 0.5 * R;
            r->label_xy[1] = zc;
        } else {
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "round geometry: piece %s: shape %d",
                                p->region.name, (int)p->shape);
        }
    }
    return VC_OK;
}

/* The far circle's chords lie between R cos(pi / (2 nc)) and R; its label
 * just inside the vertex at z = 0. */
static double circle_inner(const vc_axi_geom *g)
{
    int nc = 2 * (int)ceil(0.5 * VC_PI * g->r_far / g->h_far);
    return g->r_far * cos(0.5 * VC_PI / (nc < 8 ? 8 : nc));
}

static double circle_label(const vc_axi_geom *g)
{
    return g->r_far * (1.0 - 1e-3);
}

/* The far boundary: the half-circle (fem.outer = open) or the box, and the axis. */
static vc_status outer_boundary(axi_builder *b, const vc_axi_geom *g, vc_error *err)
{
    if (!g->far_circle) {
        /* the box: axis, then far sides; the axis is split where pieces touch it */
        seg(b, 0.0, -g->z_far, g->r_far, -g->z_far, VC_BND_FAR);
        seg(b, g->r_far, -g->z_far, g->r_far, g->z_far, VC_BND_FAR);
        seg(b, g->r_far, g->z_far, 0.0, g->z_far, VC_BND_FAR);
        seg(b, 0.0, g->z_far, 0.0, -g->z_far, VC_BND_SYM_X);
        return VC_OK;
    }
    /* the half-circle: an even number of chords about h_far long, so that a vertex
     * sits at z = 0, vertices exactly on the circle (the open boundary's modes are
     * functions of the polar angle) */
    const double R = g->r_far;
    int nc = 2 * (int)ceil(0.5 * VC_PI * R / g->h_far);
    if (nc < 8)
        nc = 8;
    if (nc > 2000)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round geometry: the far circle needs %d chords (h_far too small)", nc);
    for (int c = 0; c < nc; c++) {
        double t0 = VC_PI * c / nc, t1 = VC_PI * (c + 1) / nc;
        double x0 = c == 0 ? 0.0 : R * sin(t0), x1 = c + 1 == nc ? 0.0 : R * sin(t1);
        seg(b, x0, -R * cos(t0), x1, -R * cos(t1), VC_BND_FAR);
    }
    seg(b, 0.0, R, 0.0, -R, VC_BND_SYM_X);
    return VC_OK;
}

/* Every piece inside the far boundary (clear of the box corner or inside the circle's
 * chords), rectangles not overlapping; lo/hi get the pieces' bounding box. */
static vc_status check_pieces(const axi_builder *b, const vc_axi_geom *g, double lo[2],
                              double hi[2], vc_error *err)
{
    for (int k = 0; k < g->n_pieces; k++) {
        const double *q = g->piece[k].rect_m;
        double x0 = g->piece[k].shape == VC_AXI_RECT ? q[0] : 0.0;
        double x1 = g->piece[k].shape == VC_AXI_RECT ? q[2] : q[2];
        double y0 = g->piece[k].shape == VC_AXI_RECT ? q[1] : q[1] - q[2];
        double y1 = g->piece[k].shape == VC_AXI_RECT ? q[3] : q[1] + q[2];
        lo[0] = dmin(lo[0], x0);
        lo[1] = dmin(lo[1], y0);
        hi[0] = fmax(hi[0], x1);
        hi[1] = fmax(hi[1], y1);
        if (!g->far_circle && x1 >= g->r_far - b->eps && y1 >= g->z_far - b->eps)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "round geometry: piece %s covers the box corner",
                                g->piece[k].region.name);
        /* inside the circle's chords (their inner radius, so clear of the label) */
        if (g->far_circle && hypot(x1, fmax(fabs(y0), fabs(y1))) > circle_inner(g) - b->eps)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "round geometry: piece %s is not inside the far circle "
                                "(radius %g m)",
                                g->piece[k].region.name, g->r_far);
    }
    for (int k = 0; k < g->n_pieces; k++)
        for (int j = 0; j < k; j++) {
            const double *p = g->piece[k].rect_m, *q = g->piece[j].rect_m;
            if (g->piece[k].shape != VC_AXI_RECT || g->piece[j].shape != VC_AXI_RECT)
                continue;
            double ox = fmin(p[2], q[2]) - fmax(p[0], q[0]), oy = fmin(p[3], q[3]) - fmax(p[1], q[1]);
            if (ox > b->eps && oy > b->eps)
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "round geometry: pieces %s and %s overlap",
                                    g->piece[j].region.name, g->piece[k].region.name);
        }
    return VC_OK;
}

/* The builder's points, segments, regions and grading as a PSLG (*out). */
/* The sliding cuts (vc_axi_geom.n_cuts): plain segments, the coil's edge length along
 * them so the band's two sides keep alike spacings as the column slides (docs/fem.md
 * "Stroke sweeps"). */
static vc_status add_cuts(axi_builder *b, const vc_axi_geom *g, vc_error *err)
{
    if (g->n_cuts < 0 || g->n_cuts > 2 ||
        (g->n_cuts > 0 && !(g->cut_z_m[1] > g->cut_z_m[0] && g->cut_h_m > 0.0)))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round geometry: %d sliding cuts, z %g .. %g m, h %g m", g->n_cuts,
                            g->cut_z_m[0], g->cut_z_m[1], g->cut_h_m);
    for (int k = 0; k < g->n_cuts; k++) {
        if (!(g->cut_r_m[k] > 0.0 && g->cut_r_m[k] < g->r_far))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "round geometry: sliding cut at r = %g m", g->cut_r_m[k]);
        seg(b, g->cut_r_m[k], g->cut_z_m[0], g->cut_r_m[k], g->cut_z_m[1], VC_BND_NONE);
        grade(b, g->cut_r_m[k], g->cut_z_m[0], g->cut_r_m[k], g->cut_z_m[1], g->cut_h_m);
    }
    return VC_OK;
}

static vc_status to_pslg(const axi_builder *b, const vc_axi_geom *g, vc_pslg **out, vc_error *err)
{
    vc_pslg *p = calloc(1, sizeof *p);
    if (!p)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "round geometry: out of memory");
    p->xy = malloc(2 * (size_t)b->np * sizeof *p->xy);
    p->seg = malloc(2 * (size_t)b->ns * sizeof *p->seg);
    p->seg_tag = malloc((size_t)b->ns * sizeof *p->seg_tag);
    p->region = malloc((size_t)b->nr * sizeof *p->region);
    p->grade = malloc(5 * (size_t)(b->ng ? b->ng : 1) * sizeof *p->grade);
    if (!p->xy || !p->seg || !p->seg_tag || !p->region || !p->grade) {
        vc_pslg_free(&p);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "round geometry: out of memory");
    }
    p->n_points = b->np;
    memcpy(p->xy, b->xy, 2 * (size_t)b->np * sizeof *p->xy);
    p->n_segments = b->ns;
    for (int s = 0; s < b->ns; s++) {
        p->seg[2 * s] = b->sa[s];
        p->seg[2 * s + 1] = b->sb[s];
        p->seg_tag[s] = b->st[s];
    }
    p->n_regions = b->nr;
    memcpy(p->region, b->reg, (size_t)b->nr * sizeof *p->region);
    p->grading = g->grading;
    p->n_grade = b->ng;
    memcpy(p->grade, b->grade, 5 * (size_t)b->ng * sizeof *p->grade);
    p->axisymmetric = 1;
    *out = p;
    return VC_OK;
}

vc_status vc_geom_axi_build(const vc_axi_geom *g, vc_pslg **out, vc_error *err)
{
    *out = NULL;
    vc_axi_geom circ;
    if (g->far_circle) {
        /* the pieces' range checks below then test the circle's bounding box */
        circ = *g;
        circ.z_far = circ.r_far;
        g = &circ;
    }
    if (!(g->r_far > 0.0 && g->z_far > 0.0 && g->h_air > 0.0 && g->h_far > 0.0 &&
          g->grading >= 0.0 && isfinite(g->r_far + g->z_far + g->h_air + g->h_far + g->grading)))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round geometry: box %g x %g m, h_air %g, h_far %g, grading %g "
                            "(need > 0)",
                            g->r_far, g->z_far, g->h_air, g->h_far, g->grading);
    if (g->n_pieces < 0 || g->n_pieces > VC_AXI_MAX_PIECES)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "round geometry: %d pieces (at most %d)",
                            g->n_pieces, VC_AXI_MAX_PIECES);
    axi_builder *b = calloc(1, sizeof *b);
    if (!b)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "round geometry: out of memory");
    b->eps = 1e-9 * fmax(g->r_far, g->z_far);
    vc_region *air = &b->reg[b->nr++];
    snprintf(air->name, sizeof air->name, "air");
    air->kind = VC_REGION_AIR;
    air->h_max_m = g->h_far;
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    vc_status st = outer_boundary(b, g, err);
    if (st == VC_OK)
        st = add_pieces(b, g, err);
    if (st == VC_OK)
        st = check_pieces(b, g, lo, hi, err);
    if (st == VC_OK && g->n_pieces > 0)
        grade(b, lo[0], lo[1], hi[0], hi[1], g->h_air);
    if (st == VC_OK)
        st = add_cuts(b, g, err);
    /* the air label: just inside the box's outer corner (the circle's vertex at z = 0) */
    air->label_xy[0] = g->far_circle ? circle_label(g) : g->r_far * (1.0 - 1e-3);
    air->label_xy[1] = g->far_circle ? 0.0 : g->z_far * (1.0 - 1e-3);
    if (st == VC_OK)
        planarize(b);
    if (st == VC_OK && b->overflow)
        st = b->overflow == 2
                 ? vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "round geometry: out of memory")
                 : vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "round geometry: too many points (at most %d)", AXI_MAX_PTS);
    if (st == VC_OK)
        st = to_pslg(b, g, out, err);
    free(b);
    return st;
}

vc_axi_piece vc_axi_rect(const char *name, vc_region_kind kind, double h, double r0, double z0,
                         double r1, double z1)
{
    vc_axi_piece p;
    memset(&p, 0, sizeof p);
    p.shape = VC_AXI_RECT;
    p.rect_m[0] = r0;
    p.rect_m[1] = z0;
    p.rect_m[2] = r1;
    p.rect_m[3] = z1;
    snprintf(p.region.name, sizeof p.region.name, "%s", name);
    p.region.kind = kind;
    p.region.h_max_m = h;
    return p;
}

vc_status vc_mesh_axi_geom_from_design(const vc_design *d, double position_m, vc_axi_geom *g,
                                       double *gap_z_m, double gap_r_m[2], vc_error *err)
{
    memset(g, 0, sizeof *g);
    if (d->actuator.kind != VC_KIND_ROUND)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round geometry: actuator.kind is not round");
    const double Rc = d->round.cup_radius_m, w = d->round.cup_wall_m, tb = d->round.cup_bottom_m;
    const double tm = d->round.magnet_thickness_m, Rp = d->round.pole_radius_m;
    const double cl = d->coil.clearance_m, tpl = d->round.plate_thickness_m;
    const int ring = d->round.magnet == VC_ROUND_RING;
    double H, zg, face; /* the top, the gap's mid-height, the gap's outer face */
    double hg = d->fem.h_gap_m, hm = d->fem.h_magnet_m, hi = d->fem.h_iron_m;
    double ri = d->round.coil_inner_radius_m > 0.0 ? d->round.coil_inner_radius_m
                                                   : Rp + d->round.former_thickness_m + cl;
    double ro = ri + d->round.coil_depth_m, hc = d->round.coil_height_m;
    if (ring) {
        H = tb + d->round.magnet_height_m + d->round.pole_thickness_m;
        zg = H - 0.5 * d->round.magnet_height_m;
        face = Rc - w - tm;
    } else {
        H = tb + tm + d->round.pole_thickness_m;
        zg = H - 0.5 * d->round.pole_thickness_m;
        face = tpl > 0.0 ? ro + cl : Rc - w;
    }
    if (!(ri >= Rp + cl - 1e-12 && ro + cl <= face + 1e-12 && face < Rc - w + 1e-12 &&
          Rp < face))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round geometry: the coil (r %g .. %g mm) does not fit the gap "
                            "between the pole (%g mm) and the outer face (%g mm) with "
                            "coil.clearance %g mm",
                            ri * 1e3, ro * 1e3, Rp * 1e3, face * 1e3, cl * 1e3);
    int n = 0;
    double z0 = zg - 0.5 * hc + position_m, z1 = zg + 0.5 * hc + position_m;
    g->piece[n] = vc_axi_rect("coil", VC_REGION_COIL, hg, ri, z0, ro, z1);
    g->piece[n++].region.current_sign = 1;
    if (ring) {
        /* magnetised along +r: the gap field points outwards */
        g->piece[n] = vc_axi_rect("magnet", VC_REGION_MAGNET, hm, face, H - d->round.magnet_height_m,
                               Rc - w, H);
        g->piece[n++].region.mag_dir[0] = 1.0;
        g->piece[n++] = vc_axi_rect("pole", VC_REGION_IRON, hi, 0.0, tb, Rp, H);
    } else {
        double Rm = d->round.magnet_radius_m;
        if (!(Rm < Rc - w))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "round geometry: the disc magnet (radius %g mm) must lie "
                                "inside the wall (%g mm)",
                                Rm * 1e3, (Rc - w) * 1e3);
        /* magnetised along +z: up through the pole, out across the gap */
        g->piece[n] = vc_axi_rect("magnet", VC_REGION_MAGNET, hm, 0.0, tb, Rm, tb + tm);
        g->piece[n++].region.mag_dir[1] = 1.0;
        g->piece[n++] = vc_axi_rect("pole", VC_REGION_IRON, hi, 0.0, tb + tm, Rp, H);
    }
    g->piece[n++] = vc_axi_rect("cup_bottom", VC_REGION_IRON, hi, 0.0, 0.0, Rc, tb);
    g->piece[n++] = vc_axi_rect("cup_wall", VC_REGION_IRON, hi, Rc - w, tb, Rc, H);
    if (!ring && tpl > 0.0)
        g->piece[n++] = vc_axi_rect("plate", VC_REGION_IRON, hi, face, H - tpl, Rc - w, H);
    for (int k = 0; k < n; k++)
        g->piece[k].region.piece = k;
    g->n_pieces = n;
    double ext = fmax(Rc, fmax(H, z1) - fmin(0.0, z0));
    double far = d->fem.outer_radius_m > 0.0 ? d->fem.outer_radius_m : 5.0 * ext;
    g->r_far = far;
    g->z_far = far;
    g->h_air = d->fem.h_air_m;
    g->h_far = d->fem.h_far_m;
    g->grading = d->fem.grading;
    /* the device centred on z = 0 of the box: shift every piece down by the gap height */
    double rho = 0.0; /* the pieces' farthest corner from the origin */
    for (int k = 0; k < n; k++) {
        g->piece[k].rect_m[1] -= zg;
        g->piece[k].rect_m[3] -= zg;
        const double *q = g->piece[k].rect_m;
        rho = fmax(rho, hypot(q[2], fmax(fabs(q[1]), fabs(q[3]))));
    }
    if (d->fem.outer == VC_OUTER_OPEN) {
        /* the exact open boundary (fem/fem_axi_open.c) on a half-circle at twice
         * the device's radius: the modes it truncates decay like (1/2)^n, and
         * at least 48 chords resolve the first few dozen of them */
        g->far_circle = 1;
        g->r_far = d->fem.outer_radius_m > 0.0 ? d->fem.outer_radius_m : 2.0 * rho;
        g->z_far = g->r_far;
        g->h_far = fmin(g->h_far, VC_PI * g->r_far / 48.0);
    }
    if (gap_z_m)
        *gap_z_m = 0.0;
    if (gap_r_m) {
        gap_r_m[0] = Rp;
        gap_r_m[1] = face;
    }
    return VC_OK;
}
