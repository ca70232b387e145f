/* fem_incremental.c - the field's response to a small change of the sources at
 * an operating point: the incremental (differential) problem.
 *
 * With the residual r(A) = K(A) A - f, the exact Newton Jacobian at a converged
 * solution A0 (the tangent reluctivity nu + 2 dnu/dB^2 B B^T, anisotropic in
 * saturated iron) maps a change of the sources to the change of the field:
 * J(A0) dA = df (FEMM's "incremental permeability" problem; Meeker, FEMM 4.2
 * manual, 2.4). The Jacobian does not depend on the sources, so the engine's
 * current sources are taken as df: set the coil's unit current alone and the
 * step is dA/di, whose linkage is the incremental inductance dpsi/di. */
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

vc_status vc_fem_incremental_solve(vc_fem *f, const double *A_op, double *dA, vc_error *err)
{
    int n = f->mesh->n_nodes;
    double *r = malloc((size_t)n * sizeof *r);
    if (!r)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (incremental step)");
    int frozen = f->frozen;
    f->frozen = 0; /* the curves' tangent, never a frozen secant */
    vc_status st = vc_fem_eval(f, A_op, r, 1, err);
    f->frozen = frozen;
    if (st == VC_OK && (st = vc_fem_sparse_factorize(f->sp, err)) == VC_OK)
        f->have_factor = 1; /* an SPD matrix of this pattern: a valid preconditioner */
    if (st == VC_OK)
        st = vc_fem_sparse_solve(f->sp, f->f_src, dA, err);
    free(r);
    if (st != VC_OK)
        vc_error_prefix(err, "incremental step: ");
    return st;
}
