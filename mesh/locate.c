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
 */

struct vc_mesh_locator {
    int n_tri;
    double *txy;      /* 6 per triangle: the corners, counter-clockwise */
    double x0, y0, cw, ch;
    int nx, ny;
    int *start;       /* nx * ny + 1 */
    int *item;        /* triangle ids */
    double tol;       /* barycentric tolerance */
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
    return fmin(b[0], fmin(b[1], b[2]));
}

int vc_mesh_locate(const vc_mesh_locator *l, double x, double y, double bary[3])
{
    if (!l || !isfinite(x) || !isfinite(y))
        return -1;
    double fi = floor((x - l->x0) / l->cw), fj = floor((y - l->y0) / l->ch);
    /* a point just outside the box may still be on a boundary edge */
    if (fi < -1.0 || fj < -1.0 || fi > (double)l->nx || fj > (double)l->ny)
        return -1;
    int i = fi < 0 ? 0 : fi >= l->nx ? l->nx - 1 : (int)fi;
    int j = fj < 0 ? 0 : fj >= l->ny ? l->ny - 1 : (int)fj;
    size_t c = (size_t)j * (size_t)l->nx + (size_t)i;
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

void vc_mesh_locator_free(vc_mesh_locator **l)
{
    if (!l || !*l)
        return;
    free((*l)->txy);
    free((*l)->start);
    free((*l)->item);
    free(*l);
    *l = NULL;
}
