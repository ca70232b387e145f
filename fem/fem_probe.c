/* fem_probe.c - point queries of a solution: B at points, along lines, on grids
 * (through the mesh module's locator, built on the first query and updated, not
 * rebuilt, when the mesh moves). */
#include <math.h>
#include <stdlib.h>

#include "fem/fem_int.h"

static vc_status ensure_locator(vc_fem *f, vc_error *err)
{
    if (f->loc)
        return VC_OK;
    return vc_mesh_locator_new(f->mesh, &f->loc, err);
}

/* Element containing (x, y) or -1 in *e; a point exactly on a boundary edge is
 * retried nudged by 1e-9 of the mesh size inwards in each direction. A locator
 * updated after a mesh move (vc_fem_mesh_moved) that cannot tell (-2) is rebuilt. */
static int locate_one(vc_fem *f, double x, double y, double bary[3], vc_status *st,
                      vc_error *err)
{
    int e = vc_mesh_locate_near(f->loc, f->loc_hint, x, y, bary);
    if (e >= 0)
        f->loc_hint = e;
    if (e != -2)
        return e;
    vc_mesh_locator_free(&f->loc);
    if ((*st = vc_mesh_locator_new(f->mesh, &f->loc, err)) != VC_OK)
        return -1;
    return vc_mesh_locate(f->loc, x, y, bary);
}

static vc_status locate(vc_fem *f, double x, double y, double bary[3], int *e, vc_error *err)
{
    vc_status st = VC_OK;
    *e = locate_one(f, x, y, bary, &st, err);
    static const double dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    double h = 1e-9;
    for (int k = 0; k < 4 && *e < 0 && st == VC_OK; k++)
        *e = locate_one(f, x + h * dx[k], y + h * dy[k], bary, &st, err);
    return st;
}

vc_status vc_fem_B_at(vc_fem *f, double x, double y, double B_T[2], vc_error *err)
{
    vc_status st = ensure_locator(f, err);
    if (st != VC_OK)
        return st;
    double bary[3];
    int e;
    if ((st = locate(f, x, y, bary, &e, err)) != VC_OK)
        return st;
    if (e < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "point (%g, %g) m is outside the mesh",
                            x, y);
    if (!f->A) {
        B_T[0] = B_T[1] = 0.0;
        return VC_OK;
    }
    vc_fem_elem_B(f, f->A, e, B_T);
    return VC_OK;
}

vc_status vc_fem_B_line(vc_fem *f, double x0, double y0, double x1, double y1, int n,
                        double *xy, double *B_T, vc_error *err)
{
    if (n < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "a line needs at least 2 samples");
    vc_status st = ensure_locator(f, err);
    if (st != VC_OK)
        return st;
    f->loc_hint = f->loc_line_hint; /* lines come in families: start where the last did */
    for (int k = 0; k < n; k++) {
        double s = (double)k / (double)(n - 1);
        double x = x0 + s * (x1 - x0), y = y0 + s * (y1 - y0), bary[3];
        if (xy) {
            xy[2 * k] = x;
            xy[2 * k + 1] = y;
        }
        int e;
        if ((st = locate(f, x, y, bary, &e, err)) != VC_OK)
            return st;
        if (k == 0)
            f->loc_line_hint = f->loc_hint;
        if (e < 0 || !f->A) {
            B_T[2 * k] = B_T[2 * k + 1] = e < 0 ? (double)NAN : 0.0;
            continue;
        }
        vc_fem_elem_B(f, f->A, e, B_T + 2 * k);
    }
    return VC_OK;
}

vc_status vc_fem_sample_grid(vc_fem *f, double x0, double x1, int nx, double y0, double y1,
                             int ny, double *absB_T, double *A_Wb_per_m, vc_error *err)
{
    if (nx < 2 || ny < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "a grid needs at least 2 x 2 samples");
    vc_status st = ensure_locator(f, err);
    if (st != VC_OK)
        return st;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double x = x0 + (x1 - x0) * (double)i / (double)(nx - 1);
            double y = y0 + (y1 - y0) * (double)j / (double)(ny - 1), bary[3];
            int e;
            if ((st = locate(f, x, y, bary, &e, err)) != VC_OK)
                return st;
            size_t k = (size_t)j * (size_t)nx + (size_t)i;
            if (e < 0) {
                if (absB_T)
                    absB_T[k] = (double)NAN;
                if (A_Wb_per_m)
                    A_Wb_per_m[k] = (double)NAN;
                continue;
            }
            double B[2] = {0.0, 0.0}, a = 0.0;
            if (f->A) {
                vc_fem_elem_B(f, f->A, e, B);
                const int *t = f->mesh->tri + 3 * e;
                a = bary[0] * f->A[t[0]] + bary[1] * f->A[t[1]] + bary[2] * f->A[t[2]];
            }
            if (absB_T)
                absB_T[k] = hypot(B[0], B[1]);
            if (A_Wb_per_m)
                A_Wb_per_m[k] = a;
        }
    return VC_OK;
}

vc_status vc_fem_interpolate_from(vc_fem *f, vc_fem *src, vc_error *err)
{
    /* A of another solution (same geometry, another mesh) at this mesh's nodes;
     * nodes outside src's mesh take the value of the nearest probe inwards or 0 */
    if (!src->A)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "the source has no solution");
    vc_status st = ensure_locator(src, err);
    if (st != VC_OK)
        return st;
    const vc_mesh *m = f->mesh;
    if (!f->A) {
        f->A = calloc((size_t)m->n_nodes, sizeof *f->A);
        if (!f->A)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    }
    for (int i = 0; i < m->n_nodes; i++) {
        double x = m->xy[2 * i], y = m->xy[2 * i + 1], bary[3];
        int e;
        if ((st = locate(src, x, y, bary, &e, err)) != VC_OK)
            return st;
        if (e < 0) {
            /* on a curved boundary the two polygons differ: pull towards the origin */
            for (int k = 1; k <= 8 && e < 0; k++) {
                double s = 1.0 - 1e-3 * k;
                if ((st = locate(src, s * x, s * y, bary, &e, err)) != VC_OK)
                    return st;
            }
        }
        if (e < 0) {
            f->A[i] = 0.0;
            continue;
        }
        const int *t = src->mesh->tri + 3 * e;
        f->A[i] = bary[0] * src->A[t[0]] + bary[1] * src->A[t[1]] + bary[2] * src->A[t[2]];
    }
    return VC_OK;
}
