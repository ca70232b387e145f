/* fem_post.c - post-processing of a solution: element and node fields, region
 * means and integrals, peaks away from corners, Lorentz and Maxwell-stress
 * forces, energy. Everything per metre of depth over the modelled domain. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

static const double *sol(const vc_fem *f)
{
    return f->A;
}

void vc_fem_element_B(const vc_fem *f, double *B_T)
{
    const double *A = sol(f);
    for (int e = 0; e < f->mesh->n_tri; e++) {
        if (A)
            vc_fem_elem_B(f, A, e, B_T + 2 * e);
        else
            B_T[2 * e] = B_T[2 * e + 1] = 0.0;
    }
}

void vc_fem_element_absB(const vc_fem *f, double *absB_T)
{
    const double *A = sol(f);
    for (int e = 0; e < f->mesh->n_tri; e++) {
        double B[2] = {0.0, 0.0};
        if (A)
            vc_fem_elem_B(f, A, e, B);
        absB_T[e] = hypot(B[0], B[1]);
    }
}

void vc_fem_node_absB(const vc_fem *f, double *absB_T)
{
    const vc_mesh *m = f->mesh;
    double *w = calloc((size_t)m->n_nodes, sizeof *w);
    memset(absB_T, 0, (size_t)m->n_nodes * sizeof *absB_T);
    const double *A = sol(f);
    for (int e = 0; e < m->n_tri && A && w; e++) {
        double B[2];
        vc_fem_elem_B(f, A, e, B);
        double b = hypot(B[0], B[1]);
        for (int a = 0; a < 3; a++) {
            absB_T[m->tri[3 * e + a]] += f->area[e] * b;
            w[m->tri[3 * e + a]] += f->area[e];
        }
    }
    for (int i = 0; i < m->n_nodes && w; i++)
        absB_T[i] = w[i] > 0.0 ? absB_T[i] / w[i] : 0.0;
    free(w);
}

void vc_fem_region_mean_B(const vc_fem *f, int region, double B_T[2], double *area_m2)
{
    double s[2] = {0.0, 0.0}, ar = 0.0;
    const double *A = sol(f);
    for (int e = 0; e < f->mesh->n_tri; e++) {
        if (f->mesh->tri_region[e] != region)
            continue;
        double B[2] = {0.0, 0.0};
        if (A)
            vc_fem_elem_B(f, A, e, B);
        s[0] += f->area[e] * B[0];
        s[1] += f->area[e] * B[1];
        ar += f->area[e];
    }
    B_T[0] = ar > 0.0 ? s[0] / ar : 0.0;
    B_T[1] = ar > 0.0 ? s[1] / ar : 0.0;
    if (area_m2)
        *area_m2 = ar;
}

double vc_fem_region_integral_A(const vc_fem *f, int region)
{
    const double *A = sol(f);
    if (!A)
        return 0.0;
    double s = 0.0;
    for (int e = 0; e < f->mesh->n_tri; e++) {
        if (f->mesh->tri_region[e] != region)
            continue;
        const int *t = f->mesh->tri + 3 * e;
        s += f->area[e] * (A[t[0]] + A[t[1]] + A[t[2]]) / 3.0; /* exact for P1 */
    }
    return s;
}

/* Area of triangle t (3 x 2 coordinates) inside the rectangle r: Sutherland-Hodgman
 * clipping against the rectangle's four half-planes (Sutherland and Hodgman, CACM 17
 * (1974)), then the shoelace formula. A triangle has at most 7 vertices after them. */
static double clip_area(const double *t, const double r[4])
{
    double a[2 * 8], b[2 * 8];
    int n = 3;
    memcpy(a, t, 6 * sizeof *a);
    for (int side = 0; side < 4 && n > 0; side++) {
        int c = side & 1;                 /* 0: x, 1: y */
        double v = r[side];               /* xmin, ymin, xmax, ymax */
        double sg = side < 2 ? 1.0 : -1.0; /* keep sg (p_c - v) >= 0 */
        int m = 0;
        for (int i = 0; i < n; i++) {
            const double *p = a + 2 * i, *q = a + 2 * ((i + 1) % n);
            double dp = sg * (p[c] - v), dq = sg * (q[c] - v);
            if (dp >= 0.0) {
                b[2 * m] = p[0];
                b[2 * m + 1] = p[1];
                m++;
            }
            if ((dp >= 0.0) != (dq >= 0.0)) { /* the edge crosses the line */
                double u = dp / (dp - dq);
                b[2 * m] = p[0] + u * (q[0] - p[0]);
                b[2 * m + 1] = p[1] + u * (q[1] - p[1]);
                b[2 * m + c] = v; /* exactly on it */
                m++;
            }
        }
        n = m;
        memcpy(a, b, (size_t)(2 * n) * sizeof *a);
    }
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        const double *p = a + 2 * i, *q = a + 2 * ((i + 1) % n);
        s += p[0] * q[1] - q[0] * p[1];
    }
    return 0.5 * fabs(s);
}

vc_status vc_fem_rect_integral_B(const vc_fem *f, const double rect_m[4], double BdS_T_m2[2],
                                 double *area_m2, vc_error *err)
{
    BdS_T_m2[0] = BdS_T_m2[1] = 0.0;
    if (area_m2)
        *area_m2 = 0.0;
    if (f->gc)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "the integral of B over a rectangle is for planar meshes");
    const vc_mesh *m = f->mesh;
    const double *A = sol(f);
    double s[2] = {0.0, 0.0}, ar = 0.0;
    for (int e = 0; e < m->n_tri; e++) {
        double t[6], lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 2; c++) {
                double v = t[2 * k + c] = m->xy[2 * m->tri[3 * e + k] + c];
                lo[c] = v < lo[c] ? v : lo[c];
                hi[c] = v > hi[c] ? v : hi[c];
            }
        if (hi[0] <= rect_m[0] || lo[0] >= rect_m[2] || hi[1] <= rect_m[1] || lo[1] >= rect_m[3])
            continue; /* outside, or touching an edge only */
        int inside = lo[0] >= rect_m[0] && hi[0] <= rect_m[2] && lo[1] >= rect_m[1] &&
                     hi[1] <= rect_m[3];
        double a = inside ? f->area[e] : clip_area(t, rect_m);
        double B[2] = {0.0, 0.0};
        if (A)
            vc_fem_elem_B(f, A, e, B);
        s[0] += a * B[0];
        s[1] += a * B[1];
        ar += a;
    }
    BdS_T_m2[0] = s[0];
    BdS_T_m2[1] = s[1];
    if (area_m2)
        *area_m2 = ar;
    return VC_OK;
}

/* ---------------------------------------------------------------- peaks */

typedef struct {
    int a, b, tri;
} half_edge;

static int cmp_half(const void *x, const void *y)
{
    const half_edge *p = x, *q = y;
    if (p->a != q->a)
        return (p->a > q->a) - (p->a < q->a);
    if (p->b != q->b)
        return (p->b > q->b) - (p->b < q->b);
    return (p->tri > q->tri) - (p->tri < q->tri);
}

static int is_sym_edge(const vc_mesh *m, int a, int b)
{
    for (int k = 0; k < m->n_edges; k++) {
        int p = m->edge[2 * k], q = m->edge[2 * k + 1];
        if (((p == a && q == b) || (p == b && q == a)) &&
            (m->edge_tag[k] == VC_BND_SYM_X || m->edge_tag[k] == VC_BND_SYM_Y))
            return 1;
    }
    return 0;
}

/* Corners of a region's outline (symmetry cuts excluded): outline nodes where
 * the outline turns by more than 5 degrees or branches, and junctions where two
 * other regions meet on it (a magnet's corner against an iron face: a
 * material corner, singular like a geometric one). */
int vc_fem_region_corners(const vc_mesh *m, int region, double **xy_out, int *n_out)
{
    int nh = 0;
    for (int e = 0; e < m->n_tri; e++)
        nh += m->tri_region[e] == region ? 3 : 0;
    half_edge *h = malloc((size_t)(nh > 0 ? nh : 1) * sizeof *h);
    int *deg = calloc((size_t)m->n_nodes, sizeof *deg);
    int *nb = malloc(2 * (size_t)m->n_nodes * sizeof *nb);
    double *xy = NULL;
    int nc = 0, ok = h && deg && nb;
    if (ok) {
        int k = 0;
        for (int e = 0; e < m->n_tri; e++) {
            if (m->tri_region[e] != region)
                continue;
            for (int a = 0; a < 3; a++) {
                int p = m->tri[3 * e + a], q = m->tri[3 * e + (a + 1) % 3];
                h[k].a = p < q ? p : q;
                h[k].b = p < q ? q : p;
                h[k++].tri = e;
            }
        }
        qsort(h, (size_t)nh, sizeof *h, cmp_half);
        for (int i = 0; i < nh;) {
            int j = i + 1;
            while (j < nh && h[j].a == h[i].a && h[j].b == h[i].b)
                j++;
            if (j - i == 1 && !is_sym_edge(m, h[i].a, h[i].b)) {
                int p = h[i].a, q = h[i].b;
                if (deg[p] < 2)
                    nb[2 * p + deg[p]] = q;
                if (deg[q] < 2)
                    nb[2 * q + deg[q]] = p;
                deg[p]++;
                deg[q]++;
            }
            i = j;
        }
        xy = malloc(2 * (size_t)m->n_nodes * sizeof *xy);
        int *r1 = malloc(2 * (size_t)m->n_nodes * sizeof *r1);
        ok = xy != NULL && r1 != NULL;
        /* regions around each node: first two distinct, -2 once a third appears */
        for (int i = 0; ok && i < 2 * m->n_nodes; i++)
            r1[i] = -1;
        for (int e = 0; ok && e < m->n_tri; e++)
            for (int a = 0; a < 3; a++) {
                int *q = r1 + 2 * m->tri[3 * e + a], rg = m->tri_region[e];
                if (q[0] == -1)
                    q[0] = rg;
                else if (q[0] != rg && q[1] == -1)
                    q[1] = rg;
                else if (q[0] != rg && q[1] != rg)
                    q[0] = q[1] = -2;
            }
        for (int i = 0; ok && i < m->n_nodes; i++) {
            int corner = 0;
            if (deg[i] > 2 || (deg[i] > 0 && r1[2 * i] == -2)) {
                corner = 1;
            } else if (deg[i] == 2) {
                const double *c = m->xy + 2 * i, *p = m->xy + 2 * nb[2 * i],
                             *q = m->xy + 2 * nb[2 * i + 1];
                double ux = c[0] - p[0], uy = c[1] - p[1], vx = q[0] - c[0], vy = q[1] - c[1];
                double cr = ux * vy - uy * vx, dt = ux * vx + uy * vy;
                corner = fabs(atan2(cr, dt)) > 5.0 * M_PI / 180.0;
            }
            if (corner) {
                xy[2 * nc] = m->xy[2 * i];
                xy[2 * nc + 1] = m->xy[2 * i + 1];
                nc++;
            }
        }
        free(r1);
    }
    free(nb);
    free(deg);
    free(h);
    *xy_out = xy;
    *n_out = nc;
    return ok;
}

vc_status vc_fem_region_peak_B(const vc_fem *f, int region, double exclude_m, double *Bmax_T,
                               double xy[2], vc_error *err)
{
    const vc_mesh *m = f->mesh;
    double *cxy = NULL;
    int nc = 0;
    if (exclude_m > 0.0 && !vc_fem_region_corners(m, region, &cxy, &nc)) {
        free(cxy);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (corners)");
    }
    double best = -1.0, bx = 0.0, by = 0.0;
    const double *A = sol(f);
    for (int e = 0; e < m->n_tri; e++) {
        if (m->tri_region[e] != region)
            continue;
        const int *t = m->tri + 3 * e;
        double cx = (m->xy[2 * t[0]] + m->xy[2 * t[1]] + m->xy[2 * t[2]]) / 3.0;
        double cy = (m->xy[2 * t[0] + 1] + m->xy[2 * t[1] + 1] + m->xy[2 * t[2] + 1]) / 3.0;
        int near = 0;
        for (int k = 0; k < nc && !near; k++)
            near = hypot(cx - cxy[2 * k], cy - cxy[2 * k + 1]) <= exclude_m;
        if (near)
            continue;
        double B[2] = {0.0, 0.0};
        if (A)
            vc_fem_elem_B(f, A, e, B);
        double b = hypot(B[0], B[1]);
        if (b > best) {
            best = b;
            bx = cx;
            by = cy;
        }
    }
    free(cxy);
    if (best < 0.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "region %s has no element farther than %g m from its corners",
                            m->region[region].name, exclude_m);
    *Bmax_T = best;
    if (xy) {
        xy[0] = bx;
        xy[1] = by;
    }
    return VC_OK;
}

/* ---------------------------------------------------------------- forces */

void vc_fem_force_lorentz(const vc_fem *f, const int *in_body, const double *J_A_per_m2,
                          double F_N_per_m[2])
{
    /* F = int J e_z x B dS = int J (-By, Bx) dS (Jackson, Classical
     * Electrodynamics, eq. 5.12, per unit length). */
    const vc_mesh *m = f->mesh;
    const double *A = sol(f);
    double F[2] = {0.0, 0.0};
    for (int e = 0; e < m->n_tri && A; e++) {
        int rg = m->tri_region[e];
        if (!in_body[rg])
            continue;
        double J = J_A_per_m2 ? J_A_per_m2[rg] : f->props[rg].J_A_per_m2;
        if (J == 0.0)
            continue;
        double B[2];
        vc_fem_elem_B(f, A, e, B);
        F[0] -= J * f->area[e] * B[1];
        F[1] += J * f->area[e] * B[0];
    }
    F_N_per_m[0] = F[0];
    F_N_per_m[1] = F[1];
}

static int is_air(const vc_fem *f, int region)
{
    const vc_fem_region_props *p = &f->props[region];
    return p->material == VC_FEM_MAT_LINEAR && fabs(p->mu_r - 1.0) < 1e-12 &&
           p->J_A_per_m2 == 0.0;
}

/* 1. the body's nodes (flags) and bounding box; returns their number. */
static int mark_body(const vc_mesh *m, const int *in_body, unsigned char *body, double lo[2],
                     double hi[2])
{
    int nbody = 0;
    lo[0] = lo[1] = HUGE_VAL;
    hi[0] = hi[1] = -HUGE_VAL;
    for (int e = 0; e < m->n_tri; e++) {
        if (!in_body[m->tri_region[e]])
            continue;
        for (int a = 0; a < 3; a++) {
            int i = m->tri[3 * e + a];
            if (!body[i]) {
                body[i] = 1;
                nbody++;
            }
            for (int c = 0; c < 2; c++) {
                lo[c] = fmin(lo[c], m->xy[2 * i + c]);
                hi[c] = fmax(hi[c], m->xy[2 * i + c]);
            }
        }
    }
    return nbody;
}

/* 2. g = 1 on the body, 1 - d / shell beyond (d: distance to the nearest body
 * node), 0 past the shell: any such g gives the same force for the exact field
 * (Henrotte et al. 2004); the shell must lie in air.
 * The nearest body node comes from a bucket grid over the body's box (about two
 * body nodes a cell), searched in square rings around the node's cell until the
 * ring is farther than the best distance so far or than the shell: the same
 * minimum as comparing with every body node (exact, not an approximation), in
 * time linear in the mesh instead of (nodes x body nodes). */
typedef struct {
    double x0, y0, cell;
    int nx, ny;
    int *start, *item; /* CSR: the body nodes of cell c are item[start[c] .. start[c+1]) */
} body_grid;

static int grid_clamp(int v, int n)
{
    return v < 0 ? 0 : v >= n ? n - 1 : v;
}

static vc_status grid_build(const vc_mesh *m, const unsigned char *body, int nbody,
                            const double lo[2], const double hi[2], body_grid *bg, vc_error *err)
{
    double w = fmax(hi[0] - lo[0], 1e-12), h = fmax(hi[1] - lo[1], 1e-12);
    bg->cell = sqrt(2.0 * w * h / nbody);
    if (!(bg->cell > 0))
        bg->cell = fmax(w, h);
    bg->cell = fmax(bg->cell, fmax(w, h) / 4096); /* caps the cell count of thin bodies */
    bg->nx = (int)(w / bg->cell) + 1;
    bg->ny = (int)(h / bg->cell) + 1;
    bg->x0 = lo[0];
    bg->y0 = lo[1];
    size_t nc = (size_t)bg->nx * (size_t)bg->ny;
    bg->start = calloc(nc + 1, sizeof *bg->start);
    bg->item = malloc((size_t)nbody * sizeof *bg->item);
    if (!bg->start || !bg->item) {
        free(bg->start);
        free(bg->item);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (stress)");
    }
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 0; i < m->n_nodes; i++) {
            if (!body[i])
                continue;
            int cx = grid_clamp((int)((m->xy[2 * i] - bg->x0) / bg->cell), bg->nx);
            int cy = grid_clamp((int)((m->xy[2 * i + 1] - bg->y0) / bg->cell), bg->ny);
            size_t c = (size_t)cy * (size_t)bg->nx + (size_t)cx;
            if (pass == 0)
                bg->start[c + 1]++;
            else
                bg->item[bg->start[c]++] = i;
        }
        if (pass == 0)
            for (size_t c = 0; c < nc; c++)
                bg->start[c + 1] += bg->start[c];
        else /* the fill advanced every start by its count: shift back */
            for (size_t c = nc; c > 0; c--)
                bg->start[c] = bg->start[c - 1];
        if (pass == 1)
            bg->start[0] = 0;
    }
    return VC_OK;
}

/* Distance from (x, y) to the nearest body node when one is closer than shell_m
 * (otherwise a value >= shell_m, or HUGE_VAL). Ring r: the cells at Chebyshev index
 * distance r from the point's (clamped) cell; every node in ring r or beyond is at
 * least (r - 1) cells and at least the point's distance to the grid box away, so the
 * search stops once that bound exceeds the best distance found or the shell. */
static double grid_nearest(const vc_mesh *m, const body_grid *bg, double x, double y,
                           double shell_m)
{
    /* the point's distance to the grid box: every body node is at least this far */
    double gx1 = bg->x0 + bg->nx * bg->cell, gy1 = bg->y0 + bg->ny * bg->cell;
    double ox = x < bg->x0 ? bg->x0 - x : x > gx1 ? x - gx1 : 0;
    double oy = y < bg->y0 ? bg->y0 - y : y > gy1 ? y - gy1 : 0;
    int cx = grid_clamp((int)floor((x - bg->x0) / bg->cell), bg->nx);
    int cy = grid_clamp((int)floor((y - bg->y0) / bg->cell), bg->ny);
    int rmax = bg->nx > bg->ny ? bg->nx : bg->ny;
    double dmin = HUGE_VAL;
    for (int r = 0; r <= rmax; r++) {
        double bound = fmax(fmax((r - 1) * bg->cell, 0.0), fmax(ox, oy));
        if (bound > dmin || bound > shell_m)
            break;
        for (int jy = cy - r; jy <= cy + r; jy++) {
            if (jy < 0 || jy >= bg->ny)
                continue;
            int step = (jy == cy - r || jy == cy + r) ? 1 : 2 * r;
            for (int jx = cx - r; jx <= cx + r; jx += step > 0 ? step : 1) {
                if (jx < 0 || jx >= bg->nx)
                    continue;
                size_t c = (size_t)jy * (size_t)bg->nx + (size_t)jx;
                for (int k = bg->start[c]; k < bg->start[c + 1]; k++) {
                    int b = bg->item[k];
                    dmin = fmin(dmin, hypot(x - m->xy[2 * b], y - m->xy[2 * b + 1]));
                }
            }
        }
    }
    return dmin;
}

static vc_status shell_weight(const vc_mesh *m, const unsigned char *body, int nbody,
                              const double lo[2], const double hi[2], double shell_m, double *g,
                              vc_error *err)
{
    body_grid bg;
    vc_status st = grid_build(m, body, nbody, lo, hi, &bg, err);
    if (st != VC_OK)
        return st;
    for (int i = 0; i < m->n_nodes; i++) {
        if (body[i]) {
            g[i] = 1.0;
            continue;
        }
        double x = m->xy[2 * i], y = m->xy[2 * i + 1];
        if (x < lo[0] - shell_m || x > hi[0] + shell_m || y < lo[1] - shell_m ||
            y > hi[1] + shell_m)
            continue;
        double dmin = grid_nearest(m, &bg, x, y, shell_m);
        g[i] = dmin < shell_m ? 1.0 - dmin / shell_m : 0.0;
    }
    free(bg.start);
    free(bg.item);
    return VC_OK;
}

/* Element e's stress term T grad g (times mu0): of the field B, or of the pair
 * (B, C) twice symmetrised (the interaction of two fields). */
static void stress_term(const double B[2], const double *C, const double dg[2], double s[2])
{
    if (C) {
        double bg = B[0] * dg[0] + B[1] * dg[1], cg = C[0] * dg[0] + C[1] * dg[1];
        double bc = B[0] * C[0] + B[1] * C[1];
        s[0] = B[0] * cg + C[0] * bg - bc * dg[0];
        s[1] = B[1] * cg + C[1] * bg - bc * dg[1];
    } else {
        double bg = B[0] * dg[0] + B[1] * dg[1], b2 = B[0] * B[0] + B[1] * B[1];
        s[0] = B[0] * bg - 0.5 * b2 * dg[0];
        s[1] = B[1] * bg - 0.5 * b2 * dg[1];
    }
}

/* 3. F = -int T grad g dS over the elements where g varies (all in air). */
static vc_status stress_integral(const vc_fem *f, const double *A, const double *A_other,
                                 const double *g, double shell_m, double F[2], vc_error *err)
{
    const vc_mesh *m = f->mesh;
    F[0] = F[1] = 0.0;
    for (int e = 0; e < m->n_tri; e++) {
        const int *t = m->tri + 3 * e;
        const double *gx = f->gx + 3 * e, *gy = f->gy + 3 * e;
        double dg[2] = {gx[0] * g[t[0]] + gx[1] * g[t[1]] + gx[2] * g[t[2]],
                        gy[0] * g[t[0]] + gy[1] * g[t[1]] + gy[2] * g[t[2]]};
        if (f->gc) /* axisymmetric: gx carries the A/r term, grad g does not */
            dg[0] -= f->gc[e] * (g[t[0]] + g[t[1]] + g[t[2]]);
        if (g[t[0]] == g[t[1]] && g[t[1]] == g[t[2]])
            continue; /* constant g (inside the body or past the shell): no stress term */
        if (!is_air(f, m->tri_region[e]))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "stress shell of %g m reaches region %s (not air): use a "
                                "thinner shell", shell_m, m->region[m->tri_region[e]].name);
        double B[2], C[2], s[2];
        vc_fem_elem_B(f, A, e, B);
        if (A_other)
            vc_fem_elem_B(f, A_other, e, C);
        stress_term(B, A_other ? C : NULL, dg, s);
        F[0] -= f->area[e] * s[0] / VC_FEM_MU0;
        F[1] -= f->area[e] * s[1] / VC_FEM_MU0;
    }
    return VC_OK;
}

vc_status vc_fem_force_stress(const vc_fem *f, const int *in_body, double shell_m,
                              const double *A_other, double F_N_per_m[2], vc_error *err)
{
    const vc_mesh *m = f->mesh;
    const double *A = sol(f);
    vc_status st = VC_OK;
    F_N_per_m[0] = F_N_per_m[1] = 0.0;
    if (!A)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "no solution to take a force from");
    if (!(shell_m > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "stress shell width must be > 0");
    double *g = calloc((size_t)m->n_nodes, sizeof *g);
    unsigned char *body = calloc((size_t)m->n_nodes, 1);
    double lo[2], hi[2], F[2];
    if (!g || !body) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (stress)");
        goto done;
    }
    int nbody = mark_body(m, in_body, body, lo, hi);
    if (!nbody) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0, "stress force: empty body");
        goto done;
    }
    if ((st = shell_weight(m, body, nbody, lo, hi, shell_m, g, err)) != VC_OK ||
        (st = stress_integral(f, A, A_other, g, shell_m, F, err)) != VC_OK)
        goto done;
    F_N_per_m[0] = F[0];
    F_N_per_m[1] = F[1];
done:
    free(body);
    free(g);
    return st;
}

double vc_fem_energy(const vc_fem *f)
{
    const vc_mesh *m = f->mesh;
    const double *A = sol(f);
    double W = 0.0;
    for (int e = 0; e < m->n_tri && A; e++) {
        double B[2];
        vc_fem_elem_B(f, A, e, B);
        double b2 = B[0] * B[0] + B[1] * B[1], w;
        const vc_fem_region_props *p = &f->props[m->tri_region[e]];
        if (f->frozen) {
            w = 0.5 * f->nu_frozen[e] * b2;
        } else if (p->material == VC_FEM_MAT_BH) {
            w = vc_fem_bh_energy(p->bh, sqrt(b2));
        } else if (p->material == VC_FEM_MAT_MAGNET) {
            double dx = B[0] - p->Br_T[0], dy = B[1] - p->Br_T[1];
            w = 0.5 * (dx * dx + dy * dy) / (VC_FEM_MU0 * p->mu_r);
        } else {
            w = 0.5 * b2 / (VC_FEM_MU0 * p->mu_r);
        }
        W += w * f->area[e];
    }
    /* the exterior of an open boundary: (1/2) A^T K_open A, exact for the
     * source-free exterior (fem_open.c) */
    if (A && f->n_open && f->bc[VC_BND_FAR] == VC_FEM_BC_OPEN) {
        size_t no = (size_t)f->n_open;
        for (size_t a = 0; a < no; a++)
            for (size_t b = 0; b < no; b++)
                W += 0.5 * A[f->open_node[a]] * f->open_K[a * no + b] * A[f->open_node[b]];
    }
    return W;
}
