/* fem_axi_open.c - exact open boundary of an axisymmetric model: the
 * Dirichlet-to-Neumann map on a sphere.
 *
 * Outside the sphere rho = R (the half-circle r^2 + z^2 = R^2 of the (r, z)
 * half-plane, its ends on the axis) the azimuthal potential of a source-free,
 * decaying field is
 *     A_phi(rho, theta) = sum_{n >= 1} c_n (R / rho)^(n + 1) P_n^1(cos theta)
 * (theta from +z; separation of curl curl (A_phi e_phi) = 0 in spherical
 * coordinates, Jackson, Classical Electrodynamics, 3rd ed., 5.12 (5.121)). With
 * B_theta = -(1/rho) d(rho A_phi)/drho = (n / rho) A_phi per term, the exterior
 * energy is a boundary integral, (1/(2 mu0)) oint A_phi B_theta dS (div(A x B)
 * with curl B = 0 outside), and by the orthogonality of P_n^1 on [-1, 1]
 * (norm N_n = 2 n (n + 1) / (2 n + 1)) it is the quadratic form
 *     W_ext = (1 / (2 mu0)) sum_n (2 pi R n / N_n) d_n(A)^2,
 *     d_n(A) = int_0^pi A(R, theta) P_n^1(cos theta) sin theta dtheta.
 * Hence the block K_open = (1 / mu0) sum_n (2 pi R n / N_n) d_n d_n^T over the
 * circle's nodes, which the engine adds to the stiffness as for the planar map
 * (fem_open.c; the same construction as Givoli, "Numerical Methods for Problems
 * in Infinite Domains", 1992, ch. 3, here with associated Legendre functions
 * in place of the circle's Fourier modes). The sign of a = -A_phi does not
 * matter to a quadratic form. Truncated at min(edges, 120) modes: the
 * neglected ones decay like (r_sources / R)^(n + 1). The modes vanish on the
 * axis, consistent with A_phi = 0 there. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

#define AXI_MAX_MODES 120

typedef struct {
    double th;
    int node;
} far_node;

static int cmp_far(const void *a, const void *b)
{
    double x = ((const far_node *)a)->th, y = ((const far_node *)b)->th;
    return (x > y) - (x < y);
}

/* P_n^1(x) for n = 1..nmax into p[n - 1], with s = sqrt(1 - x^2) (no
 * Condon-Shortley phase; a sign per mode does not change d_n d_n^T):
 * (n - 1) P_n^1 = (2 n - 1) x P_{n-1}^1 - n P_{n-2}^1, P_0^1 = 0, P_1^1 = s
 * (Abramowitz & Stegun 8.5.3). */
static void legendre1(double x, double s, int nmax, double *p)
{
    double pm2 = 0.0, pm1 = s;
    p[0] = s;
    for (int n = 2; n <= nmax; n++) {
        double pn = ((2.0 * n - 1.0) * x * pm1 - (double)n * pm2) / (double)(n - 1);
        p[n - 1] = pn;
        pm2 = pm1;
        pm1 = pn;
    }
}

/* The far nodes in order of the polar angle, checked to be one chain from the
 * axis below to the axis above, every node on the circle within 2 %. */
static vc_status far_chain(const vc_mesh *m, far_node **out, int *np_out, double *R_out,
                           vc_error *err)
{
    int ne = 0;
    for (int k = 0; k < m->n_edges; k++)
        ne += m->edge_tag[k] == VC_BND_FAR;
    if (ne < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "open boundary: the mesh has %d far-boundary edges", ne);
    char *seen = calloc((size_t)m->n_nodes, 1);
    far_node *fn = malloc(((size_t)ne + 1) * sizeof *fn);
    int *rank = malloc((size_t)m->n_nodes * sizeof *rank);
    vc_status st = VC_OK;
    int np = 0;
    double R = 0.0;
    if (!seen || !fn || !rank) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
        goto done;
    }
    for (int k = 0; k < m->n_edges; k++) {
        if (m->edge_tag[k] != VC_BND_FAR)
            continue;
        for (int h = 0; h < 2; h++) {
            int p = m->edge[2 * k + h];
            if (seen[p])
                continue;
            if (np > ne) {
                st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                  "open boundary: the far edges are not one arc");
                goto done;
            }
            seen[p] = 1;
            double r = m->xy[2 * p], z = m->xy[2 * p + 1];
            fn[np].th = atan2(r, z);
            fn[np++].node = p;
            R = fmax(R, hypot(r, z));
        }
    }
    qsort(fn, (size_t)np, sizeof *fn, cmp_far);
    for (int i = 0; i < np; i++) {
        int p = fn[i].node;
        if (fabs(hypot(m->xy[2 * p], m->xy[2 * p + 1]) - R) > 0.02 * R) {
            st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                              "open boundary: node at (%g, %g) m is not on the circle r = %g m",
                              m->xy[2 * p], m->xy[2 * p + 1], R);
            goto done;
        }
        rank[p] = i;
    }
    /* one chain: np - 1 edges, each joining neighbours in angle */
    int chained = np == ne + 1;
    for (int k = 0; k < m->n_edges && chained; k++)
        if (m->edge_tag[k] == VC_BND_FAR && abs(rank[m->edge[2 * k]] - rank[m->edge[2 * k + 1]]) != 1)
            chained = 0;
    if (!chained) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                          "open boundary: the far edges are not one arc ordered in angle");
        goto done;
    }
    if (!(fn[0].th < 1e-6 && fn[np - 1].th > M_PI - 1e-6)) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                          "open boundary: the far arc (%g .. %g rad from +z) does not end on "
                          "the axis (an axisymmetric open boundary is a half-circle)",
                          fn[0].th, fn[np - 1].th);
        goto done;
    }
done:
    free(seen);
    free(rank);
    if (st != VC_OK) {
        free(fn);
        return st;
    }
    *out = fn;
    *np_out = np;
    *R_out = R;
    return VC_OK;
}

vc_status vc_fem_axi_open_build(vc_fem *f, vc_error *err)
{
    static const double gx4[4] = {-0.8611363115940526, -0.3399810435848563,
                                  0.3399810435848563, 0.8611363115940526};
    static const double gw4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                  0.3478548451374538};
    free(f->open_node);
    free(f->open_K);
    f->open_node = NULL;
    f->open_K = NULL;
    f->n_open = 0;
    f->open_sig = vc_fem_open_sig(f);
    far_node *fn = NULL;
    int np = 0;
    double R = 0.0;
    vc_status st = far_chain(f->mesh, &fn, &np, &R, err);
    if (st != VC_OK)
        return st;
    const int n_seg = np - 1, nm = n_seg < AXI_MAX_MODES ? n_seg : AXI_MAX_MODES;
    double *d = calloc((size_t)nm * (size_t)np, sizeof *d); /* d[n - 1][p] */
    double pl[AXI_MAX_MODES];
    f->open_node = malloc((size_t)np * sizeof *f->open_node);
    f->open_K = calloc((size_t)np * (size_t)np, sizeof *f->open_K);
    if (!d || !f->open_node || !f->open_K) {
        free(d);
        free(fn);
        free(f->open_node);
        free(f->open_K);
        f->open_node = NULL;
        f->open_K = NULL;
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
    }
    f->n_open = np;
    for (int i = 0; i < np; i++)
        f->open_node[i] = fn[i].node;
    /* d_n of the hat functions, 4-point Gauss-Legendre in theta on each edge */
    for (int k = 0; k < n_seg; k++) {
        double ta = fn[k].th, tb = fn[k + 1].th, L = tb - ta;
        for (int q = 0; q < 4; q++) {
            double xi = 0.5 * (1.0 + gx4[q]), w = 0.5 * gw4[q] * L, th = ta + xi * L;
            double s = sin(th);
            legendre1(cos(th), s, nm, pl);
            for (int n = 0; n < nm; n++) {
                double v = w * pl[n] * s;
                d[(size_t)n * (size_t)np + (size_t)k] += (1.0 - xi) * v;
                d[(size_t)n * (size_t)np + (size_t)k + 1] += xi * v;
            }
        }
    }
    for (int n = 1; n <= nm; n++) {
        double Nn = 2.0 * n * (n + 1.0) / (2.0 * n + 1.0);
        double wn = 2.0 * M_PI * R * (double)n / (Nn * VC_FEM_MU0);
        vc_fem_open_rank1(f, np, wn, d + (size_t)(n - 1) * (size_t)np);
    }
    free(d);
    free(fn);
    return VC_OK;
}
