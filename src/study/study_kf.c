/* study_kf.c - Kf of the coil displaced along its stroke, from the magnets' field at
 * rest (docs/study.md, "Per point").
 *
 * Without current the coil is air to the field (mu_r 1, no source), so the magnets'
 * field does not depend on where the coil is: Kf(s) = l sum_b J_b int_{R_b + s} Bx dS
 * over the bundles' rectangles R_b moved by s (Jackson eq. 5.12, as fem_actuator.c's
 * Kf), integrated exactly on the element-wise constant B of the solve at rest
 * (vc_fem_rect_integral_B). One solve per point instead of a second, half-model solve
 * with the coil at the stroke end. The parts of a rectangle outside the modelled
 * domain come from the model's mirrors: Bx is even in x and odd in y (upper magnets
 * along +x, lower along -x; docs/fem.md). */
#include <math.h>
#include <string.h>

#include "study/study_int.h"

/* int Bx dS over the full-device rectangle r, from the model's part of the plane. */
static vc_status full_bx(vc_fem *f, vc_symmetry sym, const double r[4], double *out, vc_error *err)
{
    double piece[4][4], sign[4];
    int n = 0;
    /* x: the part at x >= 0, and the part at x < 0 mirrored (Bx even in x) */
    double xs[2][2] = {{r[0], r[2]}, {0, 0}};
    int nx = 1;
    if (sym != VC_SYM_FULL) {
        nx = 0;
        if (r[2] > 0)
            xs[nx][0] = fmax(r[0], 0.0), xs[nx++][1] = r[2];
        if (r[0] < 0)
            xs[nx][0] = -fmin(r[2], 0.0), xs[nx++][1] = -r[0];
    }
    for (int i = 0; i < nx; i++) {
        if (sym != VC_SYM_QUARTER) {
            double p[4] = {xs[i][0], r[1], xs[i][1], r[3]};
            memcpy(piece[n], p, sizeof p);
            sign[n++] = 1;
            continue;
        }
        /* y: the part at y >= 0, and the part at y < 0 mirrored with Bx's sign flipped */
        if (r[3] > 0) {
            double p[4] = {xs[i][0], fmax(r[1], 0.0), xs[i][1], r[3]};
            memcpy(piece[n], p, sizeof p);
            sign[n++] = 1;
        }
        if (r[1] < 0) {
            double p[4] = {xs[i][0], -fmin(r[3], 0.0), xs[i][1], -r[1]};
            memcpy(piece[n], p, sizeof p);
            sign[n++] = -1;
        }
    }
    *out = 0;
    for (int k = 0; k < n; k++) {
        double B[2];
        vc_status st = vc_fem_rect_integral_B(f, piece[k], B, NULL, err);
        if (st != VC_OK)
            return st;
        *out += sign[k] * B[0];
    }
    return VC_OK;
}

vc_status vc_study_kf_displaced(vc_fem_actuator *act, const vc_fem_actuator_in *in, double s, double *kf,
                                vc_error *err)
{
    const vc_mesh_layout *lay = vc_fem_actuator_layout(act);
    int key = lay->n_keys / 2; /* the key whose Kf the solve reports (fem/fem.h) */
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    const vc_layout_piece *up = vc_mesh_layout_find(lay, VC_ROLE_COIL_UPPER, key);
    const vc_layout_piece *lo = vc_mesh_layout_find(lay, VC_ROLE_COIL_LOWER, key);
    if (!up || !lo || up->region < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "study: no bundles of key %d in the mesh", key);
    /* J per ampere of each bundle, as the solve's (N / S, the bundle's area S) */
    double j = in->turns / (in->geom.coil_thickness * in->geom.coil_height);
    int su = m->region[up->region].current_sign;
    int sl = lo->region >= 0 ? m->region[lo->region].current_sign : -su;
    const vc_layout_piece *b[2] = {up, lo};
    int sg[2] = {su, sl};
    double F = 0;
    for (int k = 0; k < 2; k++) {
        double r[4] = {b[k]->rect_m[0], b[k]->rect_m[1] + s, b[k]->rect_m[2], b[k]->rect_m[3] + s}, I;
        vc_status st = full_bx(vc_fem_actuator_engine(act), in->geom.symmetry, r, &I, err);
        if (st != VC_OK)
            return st;
        F += sg[k] * j * I;
    }
    *kf = in->length_m * F;
    return VC_OK;
}
