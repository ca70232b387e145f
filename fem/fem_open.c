/* fem_open.c - exact open boundary on a circle: the Dirichlet-to-Neumann map.
 *
 * Outside a circle r = R free of sources, A solves Laplace's equation and
 * decays (or stays bounded): on an arc of opening Theta whose ends are
 * symmetry cuts, A(r, s) = sum_m alpha_m phi_m(s) (R / r)^k_m, with phi_m the
 * eigenfunctions of the arc for the cuts' conditions (cos for Neumann, sin for
 * Dirichlet ends, k_m = m pi / Theta or (m + 1/2) pi / Theta; on a full circle
 * cos(n theta) and sin(n theta), k = n). Hence dA/dr = -sum (k_m / R) alpha_m phi_m
 * on r = R, and the boundary term of the weak form, -int nu0 dA/dn v ds, is the
 * symmetric positive semi-definite bilinear form
 *     b(A, v) = nu0 sum_m k_m (int A phi_m dtheta)(int v phi_m dtheta) / |phi_m|^2
 * (Givoli, "Numerical Methods for Problems in Infinite Domains", 1992, ch. 3;
 * the same map as a Kelvin transformation of the exterior, Freeman & Lowther,
 * IEEE Trans. Magn. 25 (1989) 4135). Truncated at min(edges, 120) modes; the
 * neglected modes decay like (r_sources / R)^k. It adds a dense block over the
 * circle's nodes; the constant mode (k = 0) is free, so a node is pinned when no
 * tag is Dirichlet. The mesh's boundary is a polygon with its vertices on the
 * circle (within 2 %); the angle of each node parametrises it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

#define MAX_MODES 120

vc_status vc_fem_open_build(vc_fem *f, vc_error *err)
{
    const vc_mesh *m = f->mesh;
    vc_status st = VC_OK;
    int n = m->n_nodes, ne = 0;
    free(f->open_node);
    free(f->open_K);
    f->open_node = NULL;
    f->open_K = NULL;
    f->n_open = 0;
    f->open_sig = vc_fem_open_sig(f);
    int *adj = NULL, *chain = NULL;
    double *s = NULL, *c = NULL;
    for (int k = 0; k < m->n_edges; k++)
        ne += m->edge_tag[k] == VC_BND_FAR;
    if (ne < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "open boundary: the mesh has %d far-boundary edges", ne);
    adj = malloc(2 * (size_t)n * sizeof *adj);
    chain = malloc(((size_t)ne + 1) * sizeof *chain);
    s = malloc(((size_t)ne + 1) * sizeof *s);
    if (!adj || !chain || !s) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
        goto done;
    }
    for (int i = 0; i < 2 * n; i++)
        adj[i] = -1;
    double R = 0.0;
    for (int k = 0; k < m->n_edges; k++) {
        if (m->edge_tag[k] != VC_BND_FAR)
            continue;
        for (int h = 0; h < 2; h++) {
            int a = m->edge[2 * k + h], b = m->edge[2 * k + 1 - h];
            int *slot = adj + 2 * a;
            if (slot[0] < 0)
                slot[0] = b;
            else if (slot[1] < 0)
                slot[1] = b;
            else {
                st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                  "open boundary: node %d has more than two far edges", a);
                goto done;
            }
            R = fmax(R, hypot(m->xy[2 * a], m->xy[2 * a + 1]));
        }
    }
    /* order the nodes along the arc (from an end) or around the loop */
    int first = -1;
    for (int k = 0; k < m->n_edges && first < 0; k++)
        if (m->edge_tag[k] == VC_BND_FAR) {
            int a = m->edge[2 * k];
            first = a;
        }
    int closed = 1;
    for (int k = 0; k < m->n_edges; k++) {
        if (m->edge_tag[k] != VC_BND_FAR)
            continue;
        for (int h = 0; h < 2; h++) {
            int a = m->edge[2 * k + h];
            if (adj[2 * a + 1] < 0) {
                closed = 0;
                first = a;
            }
        }
    }
    int np = 0, prev = -1, cur = first;
    double th_prev = 0.0;
    while (cur >= 0 && np <= ne) {
        double x = m->xy[2 * cur], y = m->xy[2 * cur + 1], r = hypot(x, y);
        if (fabs(r - R) > 0.02 * R) {
            st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                              "open boundary: node at (%g, %g) m is not on the circle r = %g m",
                              x, y, R);
            goto done;
        }
        double th = atan2(y, x);
        if (np > 0) { /* unwrap */
            while (th - th_prev > M_PI)
                th -= 2.0 * M_PI;
            while (th - th_prev < -M_PI)
                th += 2.0 * M_PI;
        }
        chain[np] = cur;
        s[np++] = th;
        th_prev = th;
        int nx = adj[2 * cur] != prev ? adj[2 * cur] : adj[2 * cur + 1];
        if (adj[2 * cur] == prev && adj[2 * cur + 1] == prev)
            nx = -1;
        if (closed && nx == first) {
            double th1 = atan2(m->xy[2 * first + 1], m->xy[2 * first]);
            while (th1 - th_prev > M_PI)
                th1 -= 2.0 * M_PI;
            while (th1 - th_prev < -M_PI)
                th1 += 2.0 * M_PI;
            chain[np] = first;
            s[np] = th1;
            break;
        }
        prev = cur;
        cur = nx;
    }
    int n_nodes_open = np;
    int n_seg = closed ? np : np - 1;
    if (n_seg != ne) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                          "open boundary: the far edges are not one arc or one circle");
        goto done;
    }
    /* arc parameter from 0 and its opening */
    double sign = s[n_seg] >= s[0] ? 1.0 : -1.0;
    double s0 = s[0];
    for (int k = 0; k <= n_seg; k++)
        s[k] = sign * (s[k] - s0);
    double Theta = s[n_seg];
    if (!(Theta > 1e-3)) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0, "open boundary: the arc has no opening");
        goto done;
    }
    if (closed && fabs(Theta - 2.0 * M_PI) > 1e-6) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0, "open boundary: the loop is not a circle");
        goto done;
    }
    /* conditions at the arc's ends: those of the cut each end lies on */
    int dir_end[2] = {0, 0};
    if (!closed) {
        for (int h = 0; h < 2; h++) {
            int node = chain[h ? n_seg : 0], found = 0;
            for (int k = 0; k < m->n_edges; k++) {
                int tag = m->edge_tag[k];
                if (tag == VC_BND_FAR || tag < VC_BND_SYM_X || tag > VC_BND_FAR)
                    continue;
                if (m->edge[2 * k] == node || m->edge[2 * k + 1] == node) {
                    found = 1;
                    dir_end[h] = f->bc[tag] == VC_FEM_BC_DIRICHLET;
                }
            }
            if (!found) {
                st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                  "open boundary: an end of the arc is not on a symmetry cut");
                goto done;
            }
        }
    }
    int n_modes = closed ? 2 * (n_seg / 2 < MAX_MODES ? n_seg / 2 : MAX_MODES)
                         : (n_seg < MAX_MODES ? n_seg : MAX_MODES);
    f->n_open = n_nodes_open;
    f->open_node = malloc((size_t)n_nodes_open * sizeof *f->open_node);
    f->open_K = calloc((size_t)n_nodes_open * (size_t)n_nodes_open, sizeof *f->open_K);
    c = malloc((size_t)n_nodes_open * sizeof *c);
    if (!f->open_node || !f->open_K || !c) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
        goto done;
    }
    memcpy(f->open_node, chain, (size_t)n_nodes_open * sizeof *chain);
    /* 4-point Gauss-Legendre on each edge (exact for the P1 x mode products up to
     * the resolved modes) */
    static const double gx4[4] = {-0.8611363115940526, -0.3399810435848563,
                                  0.3399810435848563, 0.8611363115940526};
    static const double gw4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                  0.3478548451374538};
    for (int mo = 0; mo < n_modes; mo++) {
        double kk, norm;
        int use_sin;
        if (closed) {
            kk = (double)(mo / 2 + 1);
            use_sin = mo % 2;
            norm = M_PI;
        } else {
            double half = dir_end[0] != dir_end[1] ? 0.5 : 0.0;
            int m0 = (!dir_end[0] && !dir_end[1]) ? 1 : 0; /* NN: skip the constant mode */
            kk = ((double)(mo + m0) + (dir_end[0] && dir_end[1] ? 1.0 : 0.0) + half) * M_PI / Theta;
            use_sin = dir_end[0];
            norm = 0.5 * Theta;
        }
        memset(c, 0, (size_t)n_nodes_open * sizeof *c);
        for (int k = 0; k < n_seg; k++) {
            int ia = k, ib = closed && k == n_seg - 1 ? 0 : k + 1;
            double sa = s[k], sb = s[k + 1], L = sb - sa;
            for (int q = 0; q < 4; q++) {
                double xi = 0.5 * (1.0 + gx4[q]), w = 0.5 * gw4[q] * L;
                double sq = sa + xi * L;
                double ph = use_sin ? sin(kk * sq) : cos(kk * sq);
                c[ia] += w * (1.0 - xi) * ph;
                c[ib] += w * xi * ph;
            }
        }
        double scale = kk / (VC_FEM_MU0 * norm);
        for (int a = 0; a < n_nodes_open; a++) {
            if (c[a] == 0.0)
                continue;
            double ca = scale * c[a];
            double *row = f->open_K + (size_t)a * (size_t)n_nodes_open;
            for (int b = 0; b < n_nodes_open; b++)
                row[b] += ca * c[b];
        }
    }
done:
    free(c);
    free(s);
    free(chain);
    free(adj);
    return st;
}
