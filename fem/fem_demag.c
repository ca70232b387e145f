/* fem_demag.c - the magnets' safety against irreversible demagnetisation: the
 * worst reverse field in any magnet element of a solution.
 *
 * A magnet on its linear recoil line B = mu0 mu_rec H + Br (docs/fem.md) holds its
 * remanence while the field along its magnetisation stays above the knee of the
 * intrinsic J(H) curve, which for sintered NdFeB lies at H = -HcJ (Furlani,
 * "Permanent Magnet and Electromechanical Devices", 2001, 2.4; Campbell,
 * "Permanent Magnet Materials and their Application", 1994, 4.2). Per element,
 * H = nu_rec (B - Br), and the reverse field is its component against the
 * magnetisation, -H . Br / |Br|. First-order elements give a constant B per
 * element; at a magnet's corner the field is singular and the element's value
 * grows with refinement, so the figure away from the corners is given beside it
 * (the same exclusion as the iron's peak, vc_fem_region_peak_B). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

/* -H . m of element e (the reverse field), or -INFINITY when it is not a magnet with Br. */
static double reverse_H(const vc_fem *f, int e)
{
    const vc_fem_region_props *p = &f->props[f->mesh->tri_region[e]];
    double br = hypot(p->Br_T[0], p->Br_T[1]);
    if (p->material != VC_FEM_MAT_MAGNET || !(br > 0.0))
        return -INFINITY;
    double B[2], nu = 1.0 / (VC_FEM_MU0 * p->mu_r);
    vc_fem_elem_B(f, f->A, e, B);
    return -nu * ((B[0] - p->Br_T[0]) * p->Br_T[0] + (B[1] - p->Br_T[1]) * p->Br_T[1]) / br;
}

/* Singular points of every magnet region with remanence, appended into one list. */
static int magnet_corners(const vc_fem *f, double **cxy, int *nc)
{
    const vc_mesh *m = f->mesh;
    *cxy = NULL;
    *nc = 0;
    for (int r = 0; r < m->n_regions; r++) {
        const vc_fem_region_props *p = &f->props[r];
        if (p->material != VC_FEM_MAT_MAGNET || !(hypot(p->Br_T[0], p->Br_T[1]) > 0.0))
            continue;
        double *xy = NULL;
        int n = 0;
        if (!vc_fem_region_corners(m, r, &xy, &n)) {
            free(xy);
            return 0;
        }
        double *all = realloc(*cxy, 2 * (size_t)(*nc + n + 1) * sizeof *all);
        if (!all) {
            free(xy);
            return 0;
        }
        if (n > 0)
            memcpy(all + 2 * *nc, xy, 2 * (size_t)n * sizeof *all);
        *cxy = all;
        *nc += n;
        free(xy);
    }
    return 1;
}

vc_status vc_fem_magnet_reverse_H(const vc_fem *f, double exclude_m, vc_fem_magnet_field *out,
                                  vc_error *err)
{
    const vc_mesh *m = f->mesh;
    memset(out, 0, sizeof *out);
    out->region = -1;
    out->H_reverse_A_per_m = out->H_far_reverse_A_per_m = -INFINITY;
    if (!f->A)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "magnet field: no solution yet");
    double *cxy = NULL;
    int nc = 0;
    if (!magnet_corners(f, &cxy, &nc)) {
        free(cxy);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (magnet corners)");
    }
    for (int e = 0; e < m->n_tri; e++) {
        double h = reverse_H(f, e);
        if (isinf(h))
            continue;
        const int *t = m->tri + 3 * e;
        double c[2];
        for (int k = 0; k < 2; k++)
            c[k] = (m->xy[2 * t[0] + k] + m->xy[2 * t[1] + k] + m->xy[2 * t[2] + k]) / 3;
        if (h > out->H_reverse_A_per_m) {
            out->H_reverse_A_per_m = h;
            out->region = m->tri_region[e];
            memcpy(out->xy_m, c, sizeof c);
        }
        int near = 0;
        for (int k = 0; k < nc && !near; k++)
            near = hypot(c[0] - cxy[2 * k], c[1] - cxy[2 * k + 1]) <= exclude_m;
        if (!near && h > out->H_far_reverse_A_per_m) {
            out->H_far_reverse_A_per_m = h;
            memcpy(out->far_xy_m, c, sizeof c);
        }
    }
    free(cxy);
    if (isinf(out->H_far_reverse_A_per_m))
        out->H_far_reverse_A_per_m = NAN;
    if (out->region < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "magnet field: no magnet element with a remanence");
    return VC_OK;
}
