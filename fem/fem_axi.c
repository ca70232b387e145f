/* fem_axi.c - axisymmetric magnetostatics in A_phi on the planar engine.
 *
 * Formulation (docs/round.md, "FEM"): the mesh lies in the (r, z) half-plane,
 * x = r >= 0, y = z. The unknown is a = -A_phi, the potential along the mesh's
 * out-of-plane direction e_r x e_z = -e_phi, so that a region's current "along
 * +z" of the planar convention is a current along -phi and every planar
 * formula for B, force and energy keeps its sign. B = curl(A_phi e_phi) gives
 *     B_r = da/dz,   B_z = -(da/dr + a/r)
 * (Jackson, Classical Electrodynamics, 3rd ed., eq. 5.35's curl in cylindrical
 * coordinates). With first-order triangles and one-point (centroid) quadrature
 * of the energy int w(|B|) 2 pi r dS, element e contributes exactly as a planar
 * element whose shape-function x-gradients are d N_a/dr + N_a(centroid)/r_c =
 * gx_a + 1 / (3 r_c) and whose area is the volume 2 pi r_c area: the planar
 * assembly, magnets, B-H Newton, CHOLMOD factorisations, energy, Lorentz force
 * and flux linkage then work unchanged, per device instead of per metre.
 *
 * Exactness near the axis: a uniform axial field is a = -B0 r / 2, linear, so
 * P1 holds it exactly and the centroid rule gives B_z = B0 in every element;
 * the discrete equations are satisfied by it too, because
 * int_e (N_a + r dN_a/dr) dS = area / 3 + gx_a area r_c is integrated exactly
 * by the centroid rule (both integrands are linear). A_phi = 0 on the axis
 * (Dirichlet on VC_BND_SYM_X) is the regularity condition of a smooth field. */
#include <math.h>
#include <stdlib.h>

#include "fem/fem_int.h"

vc_status vc_fem_axi_init(vc_fem *f, vc_error *err)
{
    const vc_mesh *m = f->mesh;
    double scale = 0.0;
    for (int i = 0; i < m->n_nodes; i++)
        scale = fmax(scale, fabs(m->xy[2 * i]) + fabs(m->xy[2 * i + 1]));
    for (int i = 0; i < m->n_nodes; i++)
        if (m->xy[2 * i] < -1e-12 * scale)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "axisymmetric mesh: node %d at r = %g m < 0", i, m->xy[2 * i]);
    f->gc = malloc((size_t)m->n_tri * sizeof *f->gc);
    if (!f->gc)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (axisymmetric fem)");
    for (int e = 0; e < m->n_tri; e++) {
        const int *t = m->tri + 3 * e;
        double rc = (m->xy[2 * t[0]] + m->xy[2 * t[1]] + m->xy[2 * t[2]]) / 3.0;
        /* rc > 0: a triangle of positive area in r >= 0 has its centroid off the axis */
        double c = 1.0 / (3.0 * rc);
        f->gc[e] = c;
        for (int a = 0; a < 3; a++)
            f->gx[3 * e + a] += c;
        f->area[e] *= 2.0 * M_PI * rc;
    }
    f->bc[VC_BND_SYM_X] = VC_FEM_BC_DIRICHLET;
    return VC_OK;
}

int vc_fem_axisymmetric(const vc_fem *f)
{
    return f->gc != NULL;
}
