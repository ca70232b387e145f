/* fem_locate.c - point location for the probes: a uniform bucket grid over the
 * mesh's bounding box, each bucket listing the triangles whose bounding box
 * overlaps it (mesh.h declares a locator, but the mesh module does not
 * provide one yet; this one is internal to fem). */
#include <math.h>
#include <stdlib.h>

#include "fem/fem_int.h"

struct vc_fem_locator {
    double x0, y0, dx, dy;
    int nx, ny;
    int *start;  /* nx * ny + 1 */
    int *tri;    /* bucket contents */
};

void vc_fem_locator_free(vc_fem_locator **lp)
{
    if (!lp || !*lp)
        return;
    free((*lp)->start);
    free((*lp)->tri);
    free(*lp);
    *lp = NULL;
}

static void cell_range(const vc_fem_locator *L, double lo, double hi, double o, double d, int n,
                       int *a, int *b)
{
    int i0 = (int)floor((lo - o) / d), i1 = (int)floor((hi - o) / d);
    *a = i0 < 0 ? 0 : i0 >= n ? n - 1 : i0;
    *b = i1 < 0 ? 0 : i1 >= n ? n - 1 : i1;
    (void)L;
}

vc_status vc_fem_locator_new(const vc_mesh *m, vc_fem_locator **out, vc_error *err)
{
    *out = NULL;
    vc_fem_locator *L = calloc(1, sizeof *L);
    if (!L)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (locator)");
    double xmin = HUGE_VAL, ymin = HUGE_VAL, xmax = -HUGE_VAL, ymax = -HUGE_VAL;
    for (int i = 0; i < m->n_nodes; i++) {
        xmin = fmin(xmin, m->xy[2 * i]);
        xmax = fmax(xmax, m->xy[2 * i]);
        ymin = fmin(ymin, m->xy[2 * i + 1]);
        ymax = fmax(ymax, m->xy[2 * i + 1]);
    }
    /* graded meshes crowd the gap: three buckets per triangle side on average */
    int side = (int)ceil(3.0 * sqrt((double)m->n_tri));
    if (side < 1)
        side = 1;
    if (side > 4096)
        side = 4096;
    L->nx = L->ny = side;
    L->x0 = xmin;
    L->y0 = ymin;
    L->dx = fmax(xmax - xmin, 1e-300) / side;
    L->dy = fmax(ymax - ymin, 1e-300) / side;
    size_t nb = (size_t)side * (size_t)side;
    L->start = calloc(nb + 1, sizeof *L->start);
    if (!L->start) {
        vc_fem_locator_free(&L);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (locator)");
    }
    for (int pass = 0; pass < 2; pass++) {
        for (int e = 0; e < m->n_tri; e++) {
            const int *t = m->tri + 3 * e;
            double lx = HUGE_VAL, ly = HUGE_VAL, hx = -HUGE_VAL, hy = -HUGE_VAL;
            for (int a = 0; a < 3; a++) {
                lx = fmin(lx, m->xy[2 * t[a]]);
                hx = fmax(hx, m->xy[2 * t[a]]);
                ly = fmin(ly, m->xy[2 * t[a] + 1]);
                hy = fmax(hy, m->xy[2 * t[a] + 1]);
            }
            int i0, i1, j0, j1;
            cell_range(L, lx, hx, L->x0, L->dx, L->nx, &i0, &i1);
            cell_range(L, ly, hy, L->y0, L->dy, L->ny, &j0, &j1);
            for (int j = j0; j <= j1; j++)
                for (int i = i0; i <= i1; i++) {
                    size_t c = (size_t)j * (size_t)L->nx + (size_t)i;
                    if (pass == 0)
                        L->start[c + 1]++;
                    else
                        L->tri[L->start[c]++] = e;
                }
        }
        if (pass == 0) {
            for (size_t c = 0; c < nb; c++)
                L->start[c + 1] += L->start[c];
            L->tri = malloc((size_t)(L->start[nb] > 0 ? L->start[nb] : 1) * sizeof *L->tri);
            if (!L->tri) {
                vc_fem_locator_free(&L);
                return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (locator)");
            }
        } else {
            for (size_t c = nb; c > 0; c--)
                L->start[c] = L->start[c - 1];
            L->start[0] = 0;
        }
    }
    *out = L;
    return VC_OK;
}

int vc_fem_locate(const vc_fem_locator *L, const vc_mesh *m, double x, double y, double bary[3])
{
    int i = (int)floor((x - L->x0) / L->dx), j = (int)floor((y - L->y0) / L->dy);
    if (i == L->nx)
        i--;
    if (j == L->ny)
        j--;
    if (i < 0 || j < 0 || i >= L->nx || j >= L->ny)
        return -1;
    size_t c = (size_t)j * (size_t)L->nx + (size_t)i;
    for (int k = L->start[c]; k < L->start[c + 1]; k++) {
        int e = L->tri[k];
        const int *t = m->tri + 3 * e;
        const double *p0 = m->xy + 2 * t[0], *p1 = m->xy + 2 * t[1], *p2 = m->xy + 2 * t[2];
        double d = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
        double l1 = ((x - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (y - p0[1])) / d;
        double l2 = ((p1[0] - p0[0]) * (y - p0[1]) - (x - p0[0]) * (p1[1] - p0[1])) / d;
        double l0 = 1.0 - l1 - l2, tol = -1e-12;
        if (l0 >= tol && l1 >= tol && l2 >= tol) {
            bary[0] = l0;
            bary[1] = l1;
            bary[2] = l2;
            return e;
        }
    }
    return -1;
}
