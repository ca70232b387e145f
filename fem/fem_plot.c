/* fem_plot.c - the field maps of a solved actuator (fem.h): the planar one
 * (vc_fem_plot_field: |B| and the flux lines over the device and a margin of air, with
 * the region interfaces and the modelled boundary drawn) and the round one
 * (vc_fem_round_plot_map: |B|, contours of psi = 2 pi r A_phi, the pieces' outlines;
 * docs/fem.md, docs/round.md), and the planar field as a VTU file (vc_fem_write_vtu). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem.h"
#include "plot/plot.h"

/* Region interfaces and the modelled boundary as segments (for the plot outline):
 * every triangle edge whose neighbour is in another region or absent. */
typedef struct {
    int a, b, tri;
} edge_rec;

static int edge_cmp(const void *x, const void *y)
{
    const edge_rec *e = x, *f = y;
    if (e->a != f->a)
        return e->a < f->a ? -1 : 1;
    return (e->b > f->b) - (e->b < f->b);
}

static double *outline(const vc_mesh *m, int *n_seg)
{
    size_t ne = (size_t)m->n_tri * 3;
    edge_rec *e = malloc(ne * sizeof *e);
    double *seg = malloc(ne * 4 * sizeof *seg);
    *n_seg = 0;
    if (!e || !seg) {
        free(e);
        free(seg);
        return NULL;
    }
    for (int t = 0; t < m->n_tri; t++)
        for (int k = 0; k < 3; k++) {
            int a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            e[3 * t + k] = (edge_rec){a < b ? a : b, a < b ? b : a, t};
        }
    qsort(e, ne, sizeof *e, edge_cmp);
    for (size_t i = 0; i < ne;) {
        size_t j = i + 1;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            j++;
        int boundary = j - i == 1;
        int interface = j - i == 2 && m->tri_region[e[i].tri] != m->tri_region[e[i + 1].tri];
        if (boundary || interface) {
            double *q = &seg[4 * (*n_seg)++];
            q[0] = m->xy[2 * e[i].a];
            q[1] = m->xy[2 * e[i].a + 1];
            q[2] = m->xy[2 * e[i].b];
            q[3] = m->xy[2 * e[i].b + 1];
        }
        i = j;
    }
    free(e);
    return seg;
}

vc_status vc_fem_plot_field(const char *path, vc_fem_actuator *act, const vc_mesh_geom *g,
                            const char *title, vc_error *err)
{
    vc_fem *f = vc_fem_actuator_engine(act);
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    /* frame: the device (the layout's bounding box, the whole row for fem.keys > 1) and a
     * margin of air, within the modelled part */
    const double *ext = vc_fem_actuator_layout(act)->extent_m;
    double X = 1.35 * ext[2];
    double Y = 1.25 * fmax(ext[3], -ext[1]);
    double x0 = g->symmetry == VC_SYM_FULL ? -X : 0, y0 = g->symmetry == VC_SYM_QUARTER ? 0 : -Y;
    int nx = 300, ny = (int)(300 * (Y - y0) / (X - x0));
    if (ny < 50)
        ny = 50;
    if (ny > 900)
        ny = 900;
    double *B = malloc((size_t)nx * (size_t)ny * sizeof *B), *A = malloc((size_t)nx * (size_t)ny * sizeof *A);
    int ns = 0;
    double *seg = outline(m, &ns);
    vc_status st = VC_OK;
    if (!B || !A || !seg)
        st = vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    if (st == VC_OK)
        st = vc_fem_sample_grid(f, x0, X, nx, y0, Y, ny, B, A, err);
    /* keep the outline segments inside the frame */
    int k = 0;
    for (int i = 0; seg && i < ns; i++) {
        double *q = &seg[4 * i];
        if (fmax(q[0], q[2]) <= X * 1.0001 && fmax(q[1], q[3]) <= Y * 1.0001 &&
            fmin(q[0], q[2]) >= x0 - 1e-12 && fmin(q[1], q[3]) >= y0 - 1e-12)
            memmove(&seg[4 * k++], q, 4 * sizeof *q);
    }
    if (st == VC_OK) {
        vc_field_plot fp = {nx, ny, x0, X, y0, Y, B, A, 24, seg, k, 1e3, "mm", "|B| (T)", title,
                            900, 0, "x", "y", 0, 0, 0};
        fp.height_px = (int)(900 * (Y - y0) / (X - x0) * 0.9) + 150;
        if (fp.height_px < 500)
            fp.height_px = 500;
        if (fp.height_px > 1600)
            fp.height_px = 1600;
        st = vc_plot_field(path, &fp, err);
    }
    free(B);
    free(A);
    free(seg);
    return st;
}

vc_status vc_fem_round_plot_map(const vc_fem_round_map *map, const char *path, const char *title,
                                vc_error *err)
{
    vc_field_plot fp;
    memset(&fp, 0, sizeof fp);
    fp.nx = map->nx;
    fp.ny = map->ny;
    fp.x0 = 0.0;
    fp.x1 = map->r1_m;
    fp.y0 = map->z0_m;
    fp.y1 = map->z1_m;
    fp.value = map->absB_T;
    fp.contour = map->psi_Wb;
    fp.n_contours = 24;
    fp.seg = map->seg;
    fp.n_seg = map->n_seg;
    fp.axis_scale = 1e3;
    fp.axis_unit = "mm";
    fp.bar_label = "|B| (T)";
    fp.title = title;
    fp.xlabel = "r";
    fp.ylabel = "z";
    fp.seg_color = 1;
    return vc_plot_field(path, &fp, err);
}

vc_status vc_fem_write_vtu(vc_fem_actuator *act, const char *path, vc_error *err)
{
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    double *nb = malloc((size_t)m->n_nodes * sizeof *nb), *cb = malloc((size_t)m->n_tri * sizeof *cb);
    vc_status st;
    if (!nb || !cb) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    } else {
        vc_fem_node_absB(vc_fem_actuator_engine(act), nb);
        vc_fem_element_absB(vc_fem_actuator_engine(act), cb);
        st = vc_mesh_write_vtu(m, path, "absB_T", nb, "absB_T", cb, err);
    }
    free(nb);
    free(cb);
    return st;
}
