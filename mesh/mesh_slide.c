/* mesh_slide.c - the sliding mesh of a stroke sweep (docs/fem.md "Stroke sweeps").
 *
 * Method. The mesh is generated once, at the rest position, with a straight cut at
 * mid-clearance (vc_mesh_geom.cut_half_height_m). The cut's interior nodes get a second
 * copy: the triangles outside the cut (|x| > x_cut) use the copy, so the mesh falls
 * apart into an inner column (the coil, its window and the air beside and beyond it)
 * and the rest. The two sides are pulled apart by a band a fraction of the local edge
 * length wide (each copy moves by BAND/2 of its shorter cut edge across the cut), and
 * the band is triangulated by zipping the two node chains together (advance the side
 * whose next node is lower; the chains share the cut's end nodes).
 *
 * A coil displacement dy moves the inner column: a node at rest height y inside it
 * moves by dy w(y), w = 1 for |y| <= y_rigid (the coil moves rigidly, so its area and
 * the winding's current density are exact at every position) falling linearly to 0 at
 * the cut's ends (the air above and below the coil stretches or compresses), and the
 * band is zipped again. Everything else stays put: the node set, the triangles outside
 * the band and their regions never change, so a solver can keep its node numbering,
 * its sparsity pattern (with the band's pairs over the sweep added, vc_mesh_slide_pairs)
 * and its factorisation from one position to the next. This is the moving-band
 * technique of rotating-machine FEM (Davat, Ren and Lajoie-Mazenc, IEEE Trans. Magn.
 * 21 (1985) 2296) on a straight band.
 */
#include "mesh/mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* band width over the shorter neighbouring cut edge: wide enough for band triangles
 * with angles above ~20 degrees, thin enough to leave the neighbours' shape */
#define BAND 0.5

typedef struct {
    int k;          /* interior nodes of this cut */
    int end[2];     /* the cut's bottom and top end nodes (shared by both chains) */
    int *in, *out;  /* k inner (original index) and outer (copy) nodes, by rest height */
    double sx;      /* +1 for the cut at +x_cut, -1 at -x_cut (its zip runs clockwise) */
} cut_chain;

struct vc_mesh_slide {
    vc_mesh mesh;        /* the working mesh (coordinates and band change per move) */
    double *xy0;         /* rest coordinates, 2 * n_nodes */
    double *wt;          /* per node: the fraction of dy it moves */
    int n_cut;           /* 1 (half model) or 2 (full) */
    cut_chain cut[2];
    int band0;           /* first band triangle */
    double dy;           /* the last move */
    double min_angle_deg;/* over the triangles a move changes */
};

static double tri_min_angle(const double *xy, const int *t, double *twoA)
{
    double m = 180.0;
    const double *p0 = xy + 2 * t[0], *p1 = xy + 2 * t[1], *p2 = xy + 2 * t[2];
    *twoA = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
    const double *P[3] = {p0, p1, p2};
    for (int a = 0; a < 3; a++) {
        const double *o = P[a], *u = P[(a + 1) % 3], *v = P[(a + 2) % 3];
        double ux = u[0] - o[0], uy = u[1] - o[1], vx = v[0] - o[0], vy = v[1] - o[1];
        double ang = atan2(fabs(ux * vy - uy * vx), ux * vx + uy * vy) * (180.0 / 3.14159265358979323846);
        if (ang < m)
            m = ang;
    }
    return m;
}

typedef struct {
    double y;
    int i;
} node_y;

static int by_y(const void *a, const void *b)
{
    const node_y *p = a, *q = b;
    return (p->y > q->y) - (p->y < q->y);
}

/* Zip chain c's band into tri (2 k triangles), counter-clockwise. */
static void zip(const vc_mesh_slide *s, const cut_chain *c, int *tri)
{
    const double *xy = s->mesh.xy;
    /* chains: end0, in[0..k-1], end1 (inner) and end0, out[0..k-1], end1 (outer) */
    int nt = 0, i = 1, j = 1; /* the next inner / outer node to take */
    int a = c->in[0], b = c->out[0];
    int *t0 = tri + 3 * nt++; /* both chains leave end0 */
    t0[0] = c->end[0];
    t0[1] = b;
    t0[2] = a;
    while (i < c->k || j < c->k) {
        int na = i < c->k ? c->in[i] : c->end[1], nb = j < c->k ? c->out[j] : c->end[1];
        /* of the two candidate triangles the one with the larger smallest angle
         * (the local Delaunay choice, Shewchuk's lecture notes on Delaunay
         * refinement, sec. 2); ties to the inner side */
        int take_a = j >= c->k;
        if (i < c->k && j < c->k) {
            int ta[3] = {a, b, na}, tb[3] = {a, b, nb};
            double s1, s2;
            take_a = tri_min_angle(xy, ta, &s1) >= tri_min_angle(xy, tb, &s2);
            s1 *= c->sx; /* positive: oriented as the zip runs on this side */
            s2 *= c->sx;
            take_a = (s1 > 0.0 && take_a) || !(s2 > 0.0); /* never a folded one */
        } else if (i < c->k) {
            take_a = 1;
        }
        int *t = tri + 3 * nt++;
        t[0] = a;
        t[1] = b;
        t[2] = take_a ? na : nb;
        if (take_a) {
            a = na;
            i++;
        } else {
            b = nb;
            j++;
        }
    }
    int *t1 = tri + 3 * nt++; /* close at end1 */
    t1[0] = a;
    t1[1] = b;
    t1[2] = c->end[1];
    for (int e = 0; e < nt; e++) { /* orientation: the full model's left cut is mirrored */
        int *q = tri + 3 * e;
        const double *p0 = xy + 2 * q[0], *p1 = xy + 2 * q[1], *p2 = xy + 2 * q[2];
        if ((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]) < 0.0) {
            int tmp = q[1];
            q[1] = q[2];
            q[2] = tmp;
        }
    }
}

/* The interior nodes and end nodes of the cut at x = xs from y = ylo to yhi (sorted by
 * height). */
static vc_status find_cut(const vc_mesh *m, double xs, double ylo, double yhi,
                          cut_chain *c, vc_error *err)
{
    const double tol = 1e-9 * fabs(xs), ytol = 1e-9 * fmax(fabs(ylo), fabs(yhi));
    c->end[0] = c->end[1] = -1;
    c->k = 0;
    c->in = malloc((size_t)m->n_nodes * sizeof *c->in);
    if (!c->in)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < m->n_nodes; i++) {
        double x = m->xy[2 * i], y = m->xy[2 * i + 1];
        if (fabs(x - xs) > tol)
            continue;
        if (fabs(y - ylo) <= ytol)
            c->end[0] = i;
        else if (fabs(y - yhi) <= ytol)
            c->end[1] = i;
        else if (y > ylo && y < yhi)
            c->in[c->k++] = i;
    }
    if (c->end[0] < 0 || c->end[1] < 0 || c->k < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "mesh: no sliding cut at x = %g m in this mesh (built without "
                            "vc_mesh_geom.cut_half_height_m?)", xs);
    node_y *ny = malloc((size_t)c->k * sizeof *ny);
    if (!ny)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int q = 0; q < c->k; q++) {
        ny[q].y = m->xy[2 * c->in[q] + 1];
        ny[q].i = c->in[q];
    }
    qsort(ny, (size_t)c->k, sizeof *ny, by_y);
    for (int q = 0; q < c->k; q++)
        c->in[q] = ny[q].i;
    free(ny);
    return VC_OK;
}

static vc_status alloc_copy(vc_mesh_slide *s, const vc_mesh *m, int n_new, int t_new,
                            vc_error *err)
{
    vc_mesh *w = &s->mesh;
    *w = *m;
    w->n_nodes = m->n_nodes + n_new;
    w->n_tri = m->n_tri + t_new;
    w->xy = malloc(2 * (size_t)w->n_nodes * sizeof *w->xy);
    w->tri = malloc(3 * (size_t)w->n_tri * sizeof *w->tri);
    w->tri_region = malloc((size_t)w->n_tri * sizeof *w->tri_region);
    w->edge = malloc(2 * (size_t)(m->n_edges ? m->n_edges : 1) * sizeof *w->edge);
    w->edge_tag = malloc((size_t)(m->n_edges ? m->n_edges : 1) * sizeof *w->edge_tag);
    w->region = malloc((size_t)m->n_regions * sizeof *w->region);
    s->xy0 = malloc(2 * (size_t)w->n_nodes * sizeof *s->xy0);
    s->wt = calloc((size_t)w->n_nodes, sizeof *s->wt);
    if (!w->xy || !w->tri || !w->tri_region || !w->edge || !w->edge_tag || !w->region || !s->xy0 ||
        !s->wt)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (sliding mesh)");
    memcpy(w->xy, m->xy, 2 * (size_t)m->n_nodes * sizeof *w->xy);
    memcpy(w->tri, m->tri, 3 * (size_t)m->n_tri * sizeof *w->tri);
    memcpy(w->tri_region, m->tri_region, (size_t)m->n_tri * sizeof *w->tri_region);
    memcpy(w->edge, m->edge, 2 * (size_t)m->n_edges * sizeof *w->edge);
    memcpy(w->edge_tag, m->edge_tag, (size_t)m->n_edges * sizeof *w->edge_tag);
    memcpy(w->region, m->region, (size_t)m->n_regions * sizeof *w->region);
    return VC_OK;
}

/* Copies of the cut's nodes for the outer side, the outer triangles re-pointed, the
 * band opened; its triangles belong to the region of the cut's neighbours (gap air). */
static vc_status open_cut(vc_mesh_slide *s, cut_chain *c, int first_copy, double xs,
                          vc_error *err)
{
    vc_mesh *w = &s->mesh;
    int *map = calloc((size_t)w->n_nodes, sizeof *map);
    if (!map)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (sliding mesh)");
    for (int q = 0; q < c->k; q++) {
        c->out[q] = first_copy + q;
        map[c->in[q]] = first_copy + q + 1;
    }
    const double sx = c->sx;
    for (int e = 0; e < s->band0; e++) {
        int *t = w->tri + 3 * e;
        if (!map[t[0]] && !map[t[1]] && !map[t[2]])
            continue;
        double cx = (w->xy[2 * t[0]] + w->xy[2 * t[1]] + w->xy[2 * t[2]]) / 3.0;
        if (sx * cx <= sx * xs)
            continue;
        for (int a = 0; a < 3; a++)
            if (map[t[a]])
                t[a] = map[t[a]] - 1;
    }
    for (int q = 0; q < c->k; q++) {
        int n = c->in[q];
        double y = w->xy[2 * n + 1];
        double yp = q > 0 ? w->xy[2 * c->in[q - 1] + 1] : w->xy[2 * c->end[0] + 1];
        double yn = q + 1 < c->k ? w->xy[2 * c->in[q + 1] + 1] : w->xy[2 * c->end[1] + 1];
        double half = 0.5 * BAND * fmin(y - yp, yn - y);
        w->xy[2 * n] = xs - sx * half;
        w->xy[2 * c->out[q]] = xs + sx * half;
        w->xy[2 * c->out[q] + 1] = y;
    }
    free(map);
    return VC_OK;
}

vc_status vc_mesh_slide_new(const vc_mesh *m, const vc_mesh_slide_opts *o, vc_mesh_slide **out,
                            vc_error *err)
{
    *out = NULL;
    /* the cut's span and the rigid part (symmetric about y = 0 unless o->span) */
    const double ylo = o->span ? o->y_cut_lo_m : -o->y_cut_m;
    const double rlo = o->span ? o->y_rigid_lo_m : -o->y_rigid_m;
    const double x2 = o->span && o->n_cut == 2 ? o->x_cut2_m : -o->x_cut_m;
    if (!(o->x_cut_m > 0.0) || !(o->y_rigid_m > rlo) || !(o->y_cut_m > o->y_rigid_m) ||
        !(rlo > ylo) || o->n_cut < 1 || o->n_cut > 2 || !(x2 < o->x_cut_m) ||
        (o->span && !(x2 > 0.0)))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "mesh: sliding cut needs x_cut > 0, y_cut_lo < y_rigid_lo < y_rigid "
                            "< y_cut, 1 or 2 cuts (the second inside the first)");
    vc_mesh_slide *s = calloc(1, sizeof *s);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    s->n_cut = o->n_cut;
    vc_status st = VC_OK;
    int n_new = 0;
    for (int c = 0; c < s->n_cut && st == VC_OK; c++) {
        st = find_cut(m, c ? x2 : o->x_cut_m, ylo, o->y_cut_m, &s->cut[c], err);
        if (st == VC_OK)
            n_new += s->cut[c].k;
    }
    if (st == VC_OK)
        st = alloc_copy(s, m, n_new, 2 * n_new, err);
    int first = m->n_nodes;
    s->band0 = m->n_tri;
    for (int c = 0; c < s->n_cut && st == VC_OK; c++) {
        cut_chain *ch = &s->cut[c];
        ch->out = malloc((size_t)ch->k * sizeof *ch->out);
        if (!ch->out) {
            st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
            break;
        }
        ch->sx = c ? -1.0 : 1.0;
        st = open_cut(s, ch, first, c ? x2 : o->x_cut_m, err);
        first += ch->k;
    }
    if (st == VC_OK) {
        /* the band's region: the gap air every cut node borders */
        int gap = m->tri_region[0];
        for (int e = 0; e < m->n_tri; e++)
            for (int a = 0; a < 3; a++)
                if (m->tri[3 * e + a] == s->cut[0].in[0])
                    gap = m->tri_region[e];
        for (int e = s->band0; e < s->mesh.n_tri; e++)
            s->mesh.tri_region[e] = gap;
        memcpy(s->xy0, s->mesh.xy, 2 * (size_t)s->mesh.n_nodes * sizeof *s->xy0);
        /* the inner column: between the cuts (their inner copies included; |x| < x_cut
         * of the planar model) and strictly between the ends */
        const double xlo = o->n_cut == 2 ? x2 : -HUGE_VAL;
        for (int i = 0; i < s->mesh.n_nodes; i++) {
            double x = s->xy0[2 * i], y = s->xy0[2 * i + 1];
            if (!o->span)
                x = fabs(x);
            if (x >= o->x_cut_m || (o->span && x <= xlo) || y >= o->y_cut_m || y <= ylo)
                continue;
            s->wt[i] = y > o->y_rigid_m  ? (o->y_cut_m - y) / (o->y_cut_m - o->y_rigid_m)
                       : y < rlo         ? (y - ylo) / (rlo - ylo)
                                         : 1.0;
        }
        st = vc_mesh_slide_move(s, 0.0, err);
    }
    if (st != VC_OK)
        vc_mesh_slide_free(&s);
    *out = s;
    return st;
}

/* The band's triangles for the current coordinates of the cuts' nodes. */
static void zip_all(vc_mesh_slide *s)
{
    int *band = s->mesh.tri + 3 * s->band0;
    for (int c = 0; c < s->n_cut; c++) {
        zip(s, &s->cut[c], band);
        band += 3 * 2 * s->cut[c].k;
    }
}

vc_status vc_mesh_slide_move(vc_mesh_slide *s, double dy, vc_error *err)
{
    vc_mesh *w = &s->mesh;
    for (int i = 0; i < w->n_nodes; i++) {
        w->xy[2 * i] = s->xy0[2 * i];
        w->xy[2 * i + 1] = s->xy0[2 * i + 1] + dy * s->wt[i];
    }
    zip_all(s);
    s->dy = dy;
    /* quality of every triangle the move changed: moved nodes, or the band */
    double qmin = 180.0;
    for (int e = 0; e < w->n_tri; e++) {
        const int *t = w->tri + 3 * e;
        if (e < s->band0 && s->wt[t[0]] == 0.0 && s->wt[t[1]] == 0.0 && s->wt[t[2]] == 0.0)
            continue;
        double twoA, q = tri_min_angle(w->xy, t, &twoA);
        if (!(twoA > 0.0))
            return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                                "mesh: the sliding mesh folds at a displacement of %g m "
                                "(triangle %d)", dy, e);
        qmin = fmin(qmin, q);
    }
    s->min_angle_deg = qmin;
    return VC_OK;
}

vc_mesh *vc_mesh_slide_mesh(vc_mesh_slide *s)
{
    return &s->mesh;
}

double vc_mesh_slide_min_angle(const vc_mesh_slide *s)
{
    return s->min_angle_deg;
}

int vc_mesh_slide_band_first(const vc_mesh_slide *s)
{
    return s->band0;
}

static int cmp_pair(const void *a, const void *b)
{
    const int *p = a, *q = b;
    if (p[0] != q[0])
        return (p[0] > q[0]) - (p[0] < q[0]);
    return (p[1] > q[1]) - (p[1] < q[1]);
}

vc_status vc_mesh_slide_pairs(vc_mesh_slide *s, const double *dy, int n, int **pairs, int *count,
                              vc_error *err)
{
    *pairs = NULL;
    *count = 0;
    int nb = s->mesh.n_tri - s->band0;
    int *p = malloc(2 * 3 * (size_t)nb * (size_t)(n > 0 ? n : 1) * sizeof *p);
    if (!p)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (band pairs)");
    double keep = s->dy;
    int np = 0;
    for (int k = 0; k < n; k++) {
        /* only the inner chains' nodes move for the zip (the outer copies and the ends
         * stay at rest); the whole mesh is moved back below */
        for (int c = 0; c < s->n_cut; c++)
            for (int q = 0; q < s->cut[c].k; q++) {
                int i = s->cut[c].in[q];
                s->mesh.xy[2 * i + 1] = s->xy0[2 * i + 1] + dy[k] * s->wt[i];
            }
        zip_all(s);
        for (int e = s->band0; e < s->mesh.n_tri; e++) {
            const int *t = s->mesh.tri + 3 * e;
            for (int a = 0; a < 3; a++) {
                int i = t[a], j = t[(a + 1) % 3];
                p[2 * np] = i < j ? i : j;
                p[2 * np + 1] = i < j ? j : i;
                np++;
            }
        }
    }
    vc_status st = vc_mesh_slide_move(s, keep, err);
    if (st != VC_OK) {
        free(p);
        return st;
    }
    qsort(p, (size_t)np, 2 * sizeof *p, cmp_pair);
    int u = 0;
    for (int k = 0; k < np; k++)
        if (u == 0 || p[2 * k] != p[2 * (u - 1)] || p[2 * k + 1] != p[2 * (u - 1) + 1]) {
            p[2 * u] = p[2 * k];
            p[2 * u + 1] = p[2 * k + 1];
            u++;
        }
    *pairs = p;
    *count = u;
    return VC_OK;
}

void vc_mesh_slide_free(vc_mesh_slide **sp)
{
    if (!sp || !*sp)
        return;
    vc_mesh_slide *s = *sp;
    free(s->mesh.xy);
    free(s->mesh.tri);
    free(s->mesh.tri_region);
    free(s->mesh.edge);
    free(s->mesh.edge_tag);
    free(s->mesh.region);
    free(s->xy0);
    free(s->wt);
    for (int c = 0; c < 2; c++) {
        free(s->cut[c].in);
        free(s->cut[c].out);
    }
    free(s);
    *sp = NULL;
}
