/* locate.c - point location in a triangle mesh through a uniform bucket grid. */
#include "mesh/mesh.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/*
 * The grid covers the nodes' bounding box with about two cells per triangle,
 * shaped like the box. Each cell lists (CSR: start[c] .. start[c+1]) every
 * triangle whose bounding box touches it, in increasing triangle order, so a
 * query tests only the triangles of one cell. Among those that contain the
 * point within a relative tolerance the one with the largest smallest
 * barycentric coordinate wins (the lowest index on ties): a point on a shared
 * edge gets a deterministic answer. The locator copies what it needs, so it
 * does not depend on the mesh staying alive.
 *
 * When the nodes move (a sliding stroke, docs/fem.md "Stroke sweeps") the grid is
 * kept and only the corners are recopied (vc_mesh_locator_update): a query takes
 * the best triangle of its stale cell as a start and walks towards the point
 * across the edge of the most negative barycentric coordinate (a visibility walk,
 * Devillers, Pion and Teillaud, "Walking in a triangulation", 2002) to a triangle
 * that contains it within the tolerance; the answer is then the same rule as the
 * grid's over every triangle sharing a corner with that one (every triangle within
 * the tolerance of the point does, the mesh being conforming), so the result is
 * the rebuilt locator's bit for bit. A walk that leaves the mesh or runs past its
 * cap returns -2: the caller rebuilds.
 */

struct vc_mesh_locator {
    int n_tri;
    double *txy;      /* 6 per triangle: the corners, counter-clockwise */
    double x0, y0, cw, ch;
    int nx, ny;
    int *start;       /* nx * ny + 1 */
    int *item;        /* triangle ids */
    double tol;       /* barycentric tolerance */
    /* after vc_mesh_locator_update: the grid is stale, the corners current */
    int moved;
    int n_nodes;
    int *tri;         /* 3 per triangle (the walk's neighbours) */
    int *fan_start;   /* node -> its triangles (CSR, increasing ids) */
    int *fan;
};

static void cell_range(const vc_mesh_locator *l, const double *q, int *i0, int *i1, int *j0,
                       int *j1)
{
    double xa = fmin(q[0], fmin(q[2], q[4])), xb = fmax(q[0], fmax(q[2], q[4]));
    double ya = fmin(q[1], fmin(q[3], q[5])), yb = fmax(q[1], fmax(q[3], q[5]));
    /* a hair of slack: a point within the barycentric tolerance outside the
     * triangle still sees it (floor is monotone, so inside points always do) */
    double sx = 1e-9 * l->cw, sy = 1e-9 * l->ch;
    *i0 = (int)floor((xa - sx - l->x0) / l->cw);
    *i1 = (int)floor((xb + sx - l->x0) / l->cw);
    *j0 = (int)floor((ya - sy - l->y0) / l->ch);
    *j1 = (int)floor((yb + sy - l->y0) / l->ch);
    *i0 = *i0 < 0 ? 0 : *i0;
    *j0 = *j0 < 0 ? 0 : *j0;
    *i1 = *i1 >= l->nx ? l->nx - 1 : *i1;
    *j1 = *j1 >= l->ny ? l->ny - 1 : *j1;
}

vc_status vc_mesh_locator_new(const vc_mesh *m, vc_mesh_locator **out, vc_error *err)
{
    *out = NULL;
    if (!m || m->n_tri <= 0 || m->n_nodes < 3 || !m->xy || !m->tri)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "locator: empty mesh");
    for (int k = 0; k < 3 * m->n_tri; k++) {
        if (m->tri[k] < 0 || m->tri[k] >= m->n_nodes)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "locator: triangle %d has node %d", k / 3, m->tri[k]);
    }
    vc_mesh_locator *l = calloc(1, sizeof *l);
    if (!l)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "locator: out of memory");
    l->n_tri = m->n_tri;
    l->txy = malloc(sizeof(double) * 6 * (size_t)m->n_tri);
    if (!l->txy)
        goto nomem;
    double xa = HUGE_VAL, xb = -HUGE_VAL, ya = HUGE_VAL, yb = -HUGE_VAL;
    for (int t = 0; t < m->n_tri; t++) {
        for (int k = 0; k < 3; k++) {
            const double *p = m->xy + 2 * m->tri[3 * t + k];
            l->txy[6 * t + 2 * k] = p[0];
            l->txy[6 * t + 2 * k + 1] = p[1];
            xa = fmin(xa, p[0]);
            xb = fmax(xb, p[0]);
            ya = fmin(ya, p[1]);
            yb = fmax(yb, p[1]);
        }
    }
    double w = xb - xa, h = yb - ya;
    if (!(w > 0) || !(h > 0) || !isfinite(w) || !isfinite(h)) {
        vc_mesh_locator_free(&l);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "locator: degenerate mesh extent");
    }
    /* about 2 cells per triangle, square-ish cells, each side capped */
    double cells = 2.0 * (double)m->n_tri;
    double side = sqrt(w * h / cells);
    double fnx = ceil(w / side), fny = ceil(h / side);
    l->nx = (int)fmin(fmax(fnx, 1.0), 4096.0);
    l->ny = (int)fmin(fmax(fny, 1.0), 4096.0);
    l->x0 = xa;
    l->y0 = ya;
    l->cw = w / l->nx;
    l->ch = h / l->ny;
    l->tol = 1e-12;
    size_t nc = (size_t)l->nx * (size_t)l->ny;
    l->start = calloc(nc + 1, sizeof(int));
    if (!l->start)
        goto nomem;
    /* pass 1: counts (in start[c + 1]); pass 2: fill */
    int64_t total = 0;
    for (int t = 0; t < m->n_tri; t++) {
        int i0, i1, j0, j1;
        cell_range(l, l->txy + 6 * t, &i0, &i1, &j0, &j1);
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++)
                l->start[(size_t)j * (size_t)l->nx + (size_t)i + 1]++;
        total += (int64_t)(i1 - i0 + 1) * (j1 - j0 + 1);
    }
    if (total > INT32_MAX / 2) {
        vc_mesh_locator_free(&l);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "locator: the grid would hold too many entries");
    }
    for (size_t c = 0; c < nc; c++)
        l->start[c + 1] += l->start[c];
    l->item = malloc(sizeof(int) * ((size_t)total + 1));
    int *fill = malloc(sizeof(int) * nc);
    if (!l->item || !fill) {
        free(fill);
        goto nomem;
    }
    memcpy(fill, l->start, sizeof(int) * nc);
    for (int t = 0; t < m->n_tri; t++) {
        int i0, i1, j0, j1;
        cell_range(l, l->txy + 6 * t, &i0, &i1, &j0, &j1);
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++)
                l->item[fill[(size_t)j * (size_t)l->nx + (size_t)i]++] = t;
    }
    free(fill);
    *out = l;
    return VC_OK;
nomem:
    vc_mesh_locator_free(&l);
    return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "locator: out of memory");
}

/* Barycentric coordinates of (x, y) in triangle q; returns the smallest. */
static double bary_of(const double *q, double x, double y, double b[3])
{
    double d = (q[2] - q[0]) * (q[5] - q[1]) - (q[3] - q[1]) * (q[4] - q[0]);
    b[1] = ((x - q[0]) * (q[5] - q[1]) - (y - q[1]) * (q[4] - q[0])) / d;
    b[2] = ((q[2] - q[0]) * (y - q[1]) - (q[3] - q[1]) * (x - q[0])) / d;
    b[0] = 1.0 - b[1] - b[2];
    double m = b[1] < b[2] ? b[1] : b[2]; /* fmin without the call (no NaN here) */
    return b[0] < m ? b[0] : m;
}

vc_status vc_mesh_locator_update(vc_mesh_locator *l, const vc_mesh *m, vc_error *err)
{
    if (!l || !m || m->n_tri != l->n_tri || m->n_nodes < 3 || !m->xy || !m->tri)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "locator: the moved mesh has another triangle count");
    if (!l->tri || l->n_nodes != m->n_nodes) {
        free(l->tri);
        free(l->fan_start);
        free(l->fan);
        l->n_nodes = m->n_nodes;
        l->tri = malloc(sizeof(int) * 3 * (size_t)m->n_tri);
        l->fan_start = malloc(sizeof(int) * ((size_t)m->n_nodes + 1));
        l->fan = malloc(sizeof(int) * 3 * (size_t)m->n_tri);
        if (!l->tri || !l->fan_start || !l->fan) {
            free(l->tri);
            free(l->fan_start);
            free(l->fan);
            l->tri = l->fan_start = l->fan = NULL;
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "locator: out of memory");
        }
    }
    for (int k = 0; k < 3 * m->n_tri; k++) {
        if (m->tri[k] < 0 || m->tri[k] >= m->n_nodes)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "locator: triangle %d has node %d", k / 3, m->tri[k]);
    }
    /* the band's triangles may re-connect as it slides: the fans are rebuilt */
    memcpy(l->tri, m->tri, sizeof(int) * 3 * (size_t)m->n_tri);
    memset(l->fan_start, 0, sizeof(int) * ((size_t)m->n_nodes + 1));
    for (int k = 0; k < 3 * m->n_tri; k++)
        l->fan_start[m->tri[k] + 1]++;
    for (int i = 0; i < m->n_nodes; i++)
        l->fan_start[i + 1] += l->fan_start[i];
    for (int t = 0; t < m->n_tri; t++)
        for (int k = 0; k < 3; k++) { /* fan_start[i] runs ahead, restored below */
            int i = m->tri[3 * t + k];
            l->fan[l->fan_start[i]++] = t;
        }
    for (int i = m->n_nodes; i > 0; i--)
        l->fan_start[i] = l->fan_start[i - 1];
    l->fan_start[0] = 0;
    for (int t = 0; t < m->n_tri; t++)
        for (int k = 0; k < 3; k++) {
            const double *p = m->xy + 2 * m->tri[3 * t + k];
            l->txy[6 * t + 2 * k] = p[0];
            l->txy[6 * t + 2 * k + 1] = p[1];
        }
    l->moved = 1;
    return VC_OK;
}

/* The triangle other than t holding nodes a and b, or -1 (a boundary edge). */
static int across(const vc_mesh_locator *l, int t, int a, int b)
{
    for (int k = l->fan_start[a]; k < l->fan_start[a + 1]; k++) {
        int u = l->fan[k];
        const int *q = l->tri + 3 * u;
        if (u != t && (q[0] == b || q[1] == b || q[2] == b))
            return u;
    }
    return -1;
}

/* The grid's rule (largest smallest coordinate, lowest index on ties) over the
 * triangles sharing a corner with t; fans hold increasing ids, so the scan runs over
 * the union in increasing order. */
static int best_around(const vc_mesh_locator *l, int t, double x, double y, double bary[3])
{
    const int *q = l->tri + 3 * t;
    int pos[3] = {l->fan_start[q[0]], l->fan_start[q[1]], l->fan_start[q[2]]};
    int best = -1, prev = -1;
    double best_min = -l->tol, b[3];
    for (;;) {
        int u = -1;
        for (int k = 0; k < 3; k++) {
            while (pos[k] < l->fan_start[q[k] + 1] && l->fan[pos[k]] <= prev)
                pos[k]++;
            if (pos[k] < l->fan_start[q[k] + 1] && (u < 0 || l->fan[pos[k]] < u))
                u = l->fan[pos[k]];
        }
        if (u < 0)
            return best;
        prev = u;
        double bmin = bary_of(l->txy + 6 * u, x, y, b);
        if (bmin > best_min || (best < 0 && bmin >= best_min)) {
            best = u;
            best_min = bmin;
            if (bary)
                memcpy(bary, b, sizeof b);
        }
    }
}

/* From triangle t (or, t < 0, the best of the stale cell c) towards (x, y). */
static int walk(const vc_mesh_locator *l, int t, size_t c, double x, double y, double bary[3])
{
    double b[3], tmin = -HUGE_VAL;
    for (int k = l->start[c]; t < 0 && k < l->start[c + 1]; k++) { /* the stale cell's best */
        double bmin = bary_of(l->txy + 6 * l->item[k], x, y, b);
        if (bmin > tmin) {
            tmin = bmin;
            t = l->item[k];
        }
    }
    if (t < 0)
        return -2;
    int cap = 64 + 4 * (int)sqrt((double)l->n_tri);
    for (int step = 0; step < cap; step++) {
        double bmin = bary_of(l->txy + 6 * t, x, y, b);
        /* well inside: no other triangle of a valid mesh comes within the tolerance
         * (the margin allows neighbours 1e5 times larger) */
        if (bmin > 1e-7) {
            if (bary)
                memcpy(bary, b, sizeof b);
            return t;
        }
        if (bmin >= -l->tol)
            return best_around(l, t, x, y, bary);
        int k = b[0] == bmin ? 0 : b[1] == bmin ? 1 : 2; /* cross the edge opposite corner k */
        const int *q = l->tri + 3 * t;
        t = across(l, t, q[(k + 1) % 3], q[(k + 2) % 3]);
        if (t < 0)
            return -2;
    }
    return -2;
}

int vc_mesh_locate(const vc_mesh_locator *l, double x, double y, double bary[3])
{
    if (!l || !isfinite(x) || !isfinite(y))
        return -1;
    double fi = floor((x - l->x0) / l->cw), fj = floor((y - l->y0) / l->ch);
    /* a point just outside the box may still be on a boundary edge */
    if (fi < -1.0 || fj < -1.0 || fi > (double)l->nx || fj > (double)l->ny)
        return l->moved ? -2 : -1; /* a moved mesh's box may have grown */
    int i = fi < 0 ? 0 : fi >= l->nx ? l->nx - 1 : (int)fi;
    int j = fj < 0 ? 0 : fj >= l->ny ? l->ny - 1 : (int)fj;
    size_t c = (size_t)j * (size_t)l->nx + (size_t)i;
    if (l->moved)
        return walk(l, -1, c, x, y, bary);
    int best = -1;
    double best_min = -l->tol, b[3];
    for (int k = l->start[c]; k < l->start[c + 1]; k++) {
        int t = l->item[k];
        double bmin = bary_of(l->txy + 6 * t, x, y, b);
        if (bmin > best_min || (best < 0 && bmin >= best_min)) {
            best = t;
            best_min = bmin;
            if (bary)
                memcpy(bary, b, sizeof b);
        }
    }
    return best;
}

int vc_mesh_locate_near(const vc_mesh_locator *l, int hint, double x, double y, double bary[3])
{
    if (!l || !l->moved || hint < 0 || hint >= l->n_tri || !isfinite(x) || !isfinite(y))
        return vc_mesh_locate(l, x, y, bary);
    int t = walk(l, hint, 0, x, y, bary);
    /* a far hint's walk may meet a notch of a non-convex domain: the stale grid's */
    return t == -2 ? vc_mesh_locate(l, x, y, bary) : t;
}

void vc_mesh_locator_free(vc_mesh_locator **l)
{
    if (!l || !*l)
        return;
    free((*l)->tri);
    free((*l)->fan_start);
    free((*l)->fan);
    free((*l)->txy);
    free((*l)->start);
    free((*l)->item);
    free(*l);
    *l = NULL;
}
