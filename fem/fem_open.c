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
#define MAX_MODES 120

/* The far boundary as a chain of nodes: built by the steps below. */
typedef struct {
    int ne;        /* far edges */
    int *adj;      /* 2 per mesh node: its far-edge neighbours, -1 if none */
    int *chain;    /* ne + 1 nodes along the arc (a loop repeats the first) */
    double *s;     /* their angles, then the arc parameter from 0 */
    int np, n_seg; /* nodes, segments */
    int closed;    /* a full circle */
    double R, Theta; /* radius, opening */
    int dir_end[2];  /* Dirichlet cut at the arc's first / last end */
} arc;

/* 1. far edges per node (at most two) and the radius. */
static vc_status far_adjacency(const vc_mesh *m, arc *a, vc_error *err)
{
    for (int i = 0; i < 2 * m->n_nodes; i++)
        a->adj[i] = -1;
    a->R = 0.0;
    for (int k = 0; k < m->n_edges; k++) {
        if (m->edge_tag[k] != VC_BND_FAR)
            continue;
        for (int h = 0; h < 2; h++) {
            int p = m->edge[2 * k + h], q = m->edge[2 * k + 1 - h];
            int *slot = a->adj + 2 * p;
            if (slot[0] < 0)
                slot[0] = q;
            else if (slot[1] < 0)
                slot[1] = q;
            else
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "open boundary: node %d has more than two far edges", p);
            a->R = fmax(a->R, hypot(m->xy[2 * p], m->xy[2 * p + 1]));
        }
    }
    return VC_OK;
}

/* The first node of the chain: an end of the arc, or any node of a loop. */
static int chain_start(const vc_mesh *m, arc *a)
{
    int first = -1;
    for (int k = 0; k < m->n_edges && first < 0; k++)
        if (m->edge_tag[k] == VC_BND_FAR)
            first = m->edge[2 * k];
    a->closed = 1;
    for (int k = 0; k < m->n_edges; k++) {
        if (m->edge_tag[k] != VC_BND_FAR)
            continue;
        for (int h = 0; h < 2; h++) {
            int p = m->edge[2 * k + h];
            if (a->adj[2 * p + 1] < 0) {
                a->closed = 0;
                first = p;
            }
        }
    }
    return first;
}

/* th shifted by whole turns to within pi of th_prev. */
static double unwrap(double th, double th_prev)
{
    while (th - th_prev > M_PI)
        th -= 2.0 * M_PI;
    while (th - th_prev < -M_PI)
        th += 2.0 * M_PI;
    return th;
}

/* 2. the nodes in order along the arc (from an end) or around the loop, with
 * their unwrapped angles; every node on the circle within 2 %. */
static vc_status order_chain(const vc_mesh *m, arc *a, vc_error *err)
{
    int first = chain_start(m, a);
    int np = 0, prev = -1, cur = first;
    double th_prev = 0.0;
    while (cur >= 0 && np <= a->ne) {
        double x = m->xy[2 * cur], y = m->xy[2 * cur + 1], r = hypot(x, y);
        if (fabs(r - a->R) > 0.02 * a->R)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "open boundary: node at (%g, %g) m is not on the circle r = %g m",
                                x, y, a->R);
        double th = atan2(y, x);
        if (np > 0)
            th = unwrap(th, th_prev);
        a->chain[np] = cur;
        a->s[np++] = th;
        th_prev = th;
        int nx = a->adj[2 * cur] != prev ? a->adj[2 * cur] : a->adj[2 * cur + 1];
        if (a->adj[2 * cur] == prev && a->adj[2 * cur + 1] == prev)
            nx = -1;
        if (a->closed && nx == first) {
            a->chain[np] = first;
            a->s[np] = unwrap(atan2(m->xy[2 * first + 1], m->xy[2 * first]), th_prev);
            break;
        }
        prev = cur;
        cur = nx;
    }
    a->np = np;
    a->n_seg = a->closed ? np : np - 1;
    if (a->n_seg != a->ne)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "open boundary: the far edges are not one arc or one circle");
    return VC_OK;
}

/* 3. the arc parameter from 0 and its opening. */
static vc_status arc_parameter(arc *a, vc_error *err)
{
    double sign = a->s[a->n_seg] >= a->s[0] ? 1.0 : -1.0;
    double s0 = a->s[0];
    for (int k = 0; k <= a->n_seg; k++)
        a->s[k] = sign * (a->s[k] - s0);
    a->Theta = a->s[a->n_seg];
    if (!(a->Theta > 1e-3))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "open boundary: the arc has no opening");
    if (a->closed && fabs(a->Theta - 2.0 * M_PI) > 1e-6)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "open boundary: the loop is not a circle");
    return VC_OK;
}

/* 4. the conditions at the arc's ends: those of the cut each end lies on. */
static vc_status arc_ends(const vc_fem *f, arc *a, vc_error *err)
{
    const vc_mesh *m = f->mesh;
    a->dir_end[0] = a->dir_end[1] = 0;
    if (a->closed)
        return VC_OK;
    for (int h = 0; h < 2; h++) {
        int node = a->chain[h ? a->n_seg : 0], found = 0;
        for (int k = 0; k < m->n_edges; k++) {
            int tag = m->edge_tag[k];
            if (tag == VC_BND_FAR || tag < VC_BND_SYM_X || tag > VC_BND_FAR)
                continue;
            if (m->edge[2 * k] == node || m->edge[2 * k + 1] == node) {
                found = 1;
                a->dir_end[h] = f->bc[tag] == VC_FEM_BC_DIRICHLET;
            }
        }
        if (!found)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "open boundary: an end of the arc is not on a symmetry cut");
    }
    return VC_OK;
}

/* 5. mode mo's contribution nu0 k (c c^T) / |phi|^2 to the DtN block, c the
 * integrals of the P1 hat functions against the mode phi (4-point
 * Gauss-Legendre on each edge: exact for the products up to the resolved modes). */
static void add_mode(vc_fem *f, const arc *a, int mo, double *c)
{
    static const double gx4[4] = {-0.8611363115940526, -0.3399810435848563,
                                  0.3399810435848563, 0.8611363115940526};
    static const double gw4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                  0.3478548451374538};
    const int no = a->np, n_seg = a->n_seg;
    const int *dir_end = a->dir_end;
    double kk, norm;
    int use_sin;
    if (a->closed) {
        kk = (double)(mo / 2 + 1);
        use_sin = mo % 2;
        norm = M_PI;
    } else {
        double half = dir_end[0] != dir_end[1] ? 0.5 : 0.0;
        int m0 = (!dir_end[0] && !dir_end[1]) ? 1 : 0; /* NN: skip the constant mode */
        kk = ((double)(mo + m0) + (dir_end[0] && dir_end[1] ? 1.0 : 0.0) + half) * M_PI / a->Theta;
        use_sin = dir_end[0];
        norm = 0.5 * a->Theta;
    }
    memset(c, 0, (size_t)no * sizeof *c);
    for (int k = 0; k < n_seg; k++) {
        int ia = k, ib = a->closed && k == n_seg - 1 ? 0 : k + 1;
        double sa = a->s[k], sb = a->s[k + 1], L = sb - sa;
        for (int q = 0; q < 4; q++) {
            double xi = 0.5 * (1.0 + gx4[q]), w = 0.5 * gw4[q] * L;
            double sq = sa + xi * L;
            double ph = use_sin ? sin(kk * sq) : cos(kk * sq);
            c[ia] += w * (1.0 - xi) * ph;
            c[ib] += w * xi * ph;
        }
    }
    vc_fem_open_rank1(f, no, kk / (VC_FEM_MU0 * norm), c);
}

/* 6. the dense block over the chain's nodes, min(edges, 120) modes. */
static vc_status build_block(vc_fem *f, const arc *a, vc_error *err)
{
    const int no = a->np, n_seg = a->n_seg;
    int n_modes = a->closed ? 2 * (n_seg / 2 < MAX_MODES ? n_seg / 2 : MAX_MODES)
                            : (n_seg < MAX_MODES ? n_seg : MAX_MODES);
    f->n_open = no;
    f->open_node = malloc((size_t)no * sizeof *f->open_node);
    f->open_K = calloc((size_t)no * (size_t)no, sizeof *f->open_K);
    double *c = malloc((size_t)no * sizeof *c);
    vc_status st = VC_OK;
    if (!f->open_node || !f->open_K || !c) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
    } else {
        memcpy(f->open_node, a->chain, (size_t)no * sizeof *a->chain);
        for (int mo = 0; mo < n_modes; mo++)
            add_mode(f, a, mo, c);
    }
    free(c);
    return st;
}

vc_status vc_fem_open_build(vc_fem *f, vc_error *err)
{
    if (vc_fem_axisymmetric(f))
        return vc_fem_axi_open_build(f, err); /* the sphere's map (fem_axi_open.c) */
    const vc_mesh *m = f->mesh;
    vc_status st = VC_OK;
    free(f->open_node);
    free(f->open_K);
    f->open_node = NULL;
    f->open_K = NULL;
    f->n_open = 0;
    f->open_sig = vc_fem_open_sig(f);
    arc a;
    memset(&a, 0, sizeof a);
    for (int k = 0; k < m->n_edges; k++)
        a.ne += m->edge_tag[k] == VC_BND_FAR;
    if (a.ne < 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "open boundary: the mesh has %d far-boundary edges", a.ne);
    a.adj = malloc(2 * (size_t)m->n_nodes * sizeof *a.adj);
    a.chain = malloc(((size_t)a.ne + 1) * sizeof *a.chain);
    a.s = malloc(((size_t)a.ne + 1) * sizeof *a.s);
    if (!a.adj || !a.chain || !a.s)
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
    if (st == VC_OK && (st = far_adjacency(m, &a, err)) == VC_OK &&
        (st = order_chain(m, &a, err)) == VC_OK && (st = arc_parameter(&a, err)) == VC_OK &&
        (st = arc_ends(f, &a, err)) == VC_OK)
        st = build_block(f, &a, err);
    free(a.s);
    free(a.chain);
    free(a.adj);
    return st;
}
