/* fem_engine.c - the solver object: regions, boundary conditions, element
 * geometry, the fixed sparsity pattern with its scatter map, the open boundary.
 *
 * Invariants: the pattern covers every node (free or not), upper triangle,
 * columns sorted; scatter[9e + 3a + b] (a <= b local indices) is the position of
 * the entry of element e's nodes (t_a, t_b) in the value array. Dirichlet nodes
 * (A = 0) are eliminated inside the pattern: their rows and columns get no
 * element entries and a diagonal nu0, so one CHOLMOD analysis serves every
 * choice of Dirichlet/Neumann tags. The open-boundary block (dense over the
 * circle's nodes) is part of the pattern only when some tag is OPEN. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

const char *vc_fem_material_str(vc_fem_material m)
{
    switch (m) {
    case VC_FEM_MAT_LINEAR: return "linear";
    case VC_FEM_MAT_BH: return "bh";
    case VC_FEM_MAT_MAGNET: return "magnet";
    }
    return "?";
}

const char *vc_fem_bc_str(vc_fem_bc b)
{
    switch (b) {
    case VC_FEM_BC_NEUMANN: return "neumann";
    case VC_FEM_BC_DIRICHLET: return "dirichlet";
    case VC_FEM_BC_OPEN: return "open";
    }
    return "?";
}

const char *vc_fem_linear_str(vc_fem_linear l)
{
    switch (l) {
    case VC_FEM_LIN_REFACTOR: return "refactor";
    case VC_FEM_LIN_PCG: return "pcg";
    }
    return "?";
}

const char *vc_fem_end_str(vc_fem_end e)
{
    switch (e) {
    case VC_FEM_END_NONE: return "not solved";
    case VC_FEM_END_CONVERGED: return "converged";
    case VC_FEM_END_ZERO: return "no sources";
    case VC_FEM_END_MAX_ITER: return "iteration cap reached";
    case VC_FEM_END_LINE_SEARCH: return "line search failed";
    }
    return "?";
}

/* Element areas and shape-function gradients from the mesh's coordinates. */
static vc_status elem_geometry(vc_fem *f, vc_error *err)
{
    const vc_mesh *m = f->mesh;
    /* P1 shape-function gradients: grad N_i = (y_j - y_k, x_k - x_j) / (2 area),
     * (i, j, k) cyclic (Jin, sec. 4.2). */
    for (int e = 0; e < m->n_tri; e++) {
        const int *t = m->tri + 3 * e;
        for (int a = 0; a < 3; a++) {
            if (t[a] < 0 || t[a] >= m->n_nodes) {
                return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                    "triangle %d has node index %d out of range", e, t[a]);
            }
        }
        if (m->tri_region[e] < 0 || m->tri_region[e] >= m->n_regions) {
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "triangle %d has region %d", e,
                                m->tri_region[e]);
        }
        const double *p0 = m->xy + 2 * t[0], *p1 = m->xy + 2 * t[1], *p2 = m->xy + 2 * t[2];
        double twoA = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
        if (!(twoA > 0.0)) {
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "triangle %d is degenerate or clockwise (2 area %g m^2)", e, twoA);
        }
        const double *P[3] = {p0, p1, p2};
        for (int a = 0; a < 3; a++) {
            const double *pj = P[(a + 1) % 3], *pk = P[(a + 2) % 3];
            f->gx[3 * e + a] = (pj[1] - pk[1]) / twoA;
            f->gy[3 * e + a] = (pk[0] - pj[0]) / twoA;
        }
        f->area[e] = 0.5 * twoA;
    }
    return VC_OK;
}

vc_status vc_fem_new(const vc_mesh *m, vc_fem **out, vc_error *err)
{
    *out = NULL;
    if (!m || m->n_nodes < 3 || m->n_tri < 1 || m->n_regions < 1)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "empty mesh");
    vc_fem *f = calloc(1, sizeof *f);
    if (!f)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (fem)");
    f->mesh = m;
    size_t nt = (size_t)m->n_tri;
    f->props = calloc((size_t)m->n_regions, sizeof *f->props);
    f->area = malloc(nt * sizeof *f->area);
    f->gx = malloc(3 * nt * sizeof *f->gx);
    f->gy = malloc(3 * nt * sizeof *f->gy);
    f->fixed = calloc((size_t)m->n_nodes, 1);
    if (!f->props || !f->area || !f->gx || !f->gy || !f->fixed) {
        vc_fem_free(&f);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (fem, %d triangles)",
                            m->n_tri);
    }
    for (int r = 0; r < m->n_regions; r++) {
        vc_fem_region_props *p = &f->props[r];
        p->material = VC_FEM_MAT_LINEAR;
        p->mu_r = m->region[r].kind == VC_REGION_IRON ? 1000.0 : 1.0;
    }
    f->bc[VC_BND_SYM_X] = VC_FEM_BC_NEUMANN;
    f->bc[VC_BND_SYM_Y] = VC_FEM_BC_NEUMANN;
    f->bc[VC_BND_FAR] = VC_FEM_BC_DIRICHLET;
    vc_status st = elem_geometry(f, err);
    if (st != VC_OK) {
        vc_fem_free(&f);
        return st;
    }
    st = m->axisymmetric ? vc_fem_axi_init(f, err) : VC_OK;
    if (st != VC_OK) {
        vc_fem_free(&f);
        return st;
    }
    *out = f;
    return VC_OK;
}

static void drop_pattern(vc_fem *f)
{
    vc_fem_sparse_free(&f->sp);
    free(f->colptr);
    free(f->rowind);
    free(f->scatter);
    free(f->open_node);
    free(f->open_K);
    free(f->open_pos);
    f->colptr = f->rowind = f->scatter = f->open_node = f->open_pos = NULL;
    f->open_K = NULL;
    f->n_open = 0;
    f->have_factor = 0;
}

void vc_fem_free(vc_fem **fp)
{
    if (!fp || !*fp)
        return;
    vc_fem *f = *fp;
    drop_pattern(f);
    vc_mesh_locator_free(&f->loc);
    free(f->props);
    free(f->area);
    free(f->gx);
    free(f->gy);
    free(f->gc);
    free(f->fixed);
    free(f->nu_frozen);
    free(f->extra);
    free(f->A);
    free(f->f_src);
    free(f->r);
    free(f->work);
    free(f);
    *fp = NULL;
}

vc_status vc_fem_set_region(vc_fem *f, int region, const vc_fem_region_props *p, vc_error *err)
{
    if (region < 0 || region >= f->mesh->n_regions)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "no region %d (mesh has %d)", region,
                            f->mesh->n_regions);
    const char *nm = f->mesh->region[region].name;
    if (!isfinite(p->J_A_per_m2))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "region %s: current density not finite", nm);
    switch (p->material) {
    case VC_FEM_MAT_LINEAR:
    case VC_FEM_MAT_MAGNET:
        if (!(p->mu_r >= 1e-3 && p->mu_r < 1e9))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "region %s: relative permeability %g out of range", nm, p->mu_r);
        /* |Br| is not bounded: equivalent sources (a permeable body in an applied
         * field, test_fem.c) use values far above any magnet's */
        if (p->material == VC_FEM_MAT_MAGNET && (!isfinite(p->Br_T[0]) || !isfinite(p->Br_T[1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "region %s: remanence not finite", nm);
        break;
    case VC_FEM_MAT_BH:
        if (!p->bh)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "region %s: no B-H curve given", nm);
        break;
    default:
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "region %s: unknown material", nm);
    }
    f->props[region] = *p;
    return VC_OK;
}

void vc_fem_get_region(const vc_fem *f, int region, vc_fem_region_props *p)
{
    *p = f->props[region];
}

vc_status vc_fem_set_bc(vc_fem *f, vc_boundary_tag tag, vc_fem_bc bc, vc_error *err)
{
    if (tag < VC_BND_SYM_X || tag > VC_BND_FAR)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "no boundary tag %d", (int)tag);
    if (bc == VC_FEM_BC_OPEN && tag != VC_BND_FAR)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "the open boundary applies to the far boundary only");
    if (f->gc && tag == VC_BND_SYM_X && bc != VC_FEM_BC_DIRICHLET)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "axisymmetric model: the axis (x = 0) is A_phi = 0 (Dirichlet)");
    if (bc != f->bc[tag])
        f->have_factor = 0;
    f->bc[tag] = bc;
    return VC_OK;
}

vc_status vc_fem_set_frozen(vc_fem *f, int frozen, vc_error *err)
{
    if (!frozen) {
        f->frozen = 0;
        return VC_OK;
    }
    if (!f->A)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "frozen permeability needs a solution to freeze");
    if (!f->nu_frozen) {
        f->nu_frozen = malloc((size_t)f->mesh->n_tri * sizeof *f->nu_frozen);
        if (!f->nu_frozen)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (frozen)");
    }
    f->frozen = 0;
    for (int e = 0; e < f->mesh->n_tri; e++) {
        double B[2];
        vc_fem_elem_B(f, f->A, e, B);
        f->nu_frozen[e] = vc_fem_elem_nu(f, e, B[0] * B[0] + B[1] * B[1], NULL);
    }
    f->frozen = 1;
    return VC_OK;
}

double vc_fem_elem_nu(const vc_fem *f, int e, double b, double *c2)
{
    if (c2)
        *c2 = 0.0;
    if (f->frozen)
        return f->nu_frozen[e];
    const vc_fem_region_props *p = &f->props[f->mesh->tri_region[e]];
    if (p->material != VC_FEM_MAT_BH)
        return 1.0 / (VC_FEM_MU0 * p->mu_r);
    if (f->b_override > 0.0)
        return vc_fem_bh_nu(p->bh, f->b_override, NULL);
    double dnu;
    double nu = vc_fem_bh_nu(p->bh, b, &dnu);
    if (c2)
        *c2 = 2.0 * dnu;
    return nu;
}

const vc_mesh *vc_fem_mesh(const vc_fem *f)
{
    return f->mesh;
}

void vc_fem_drop_factor(vc_fem *f)
{
    f->have_factor = 0;
}

double vc_fem_analyse_s(const vc_fem *f)
{
    return f->sp ? vc_fem_sparse_analyse_s(f->sp) : 0.0;
}

const double *vc_fem_potential(const vc_fem *f)
{
    return f->A;
}

vc_status vc_fem_set_potential(vc_fem *f, const double *A, vc_error *err)
{
    if (!f->A) {
        f->A = malloc((size_t)f->mesh->n_nodes * sizeof *f->A);
        if (!f->A)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    }
    memcpy(f->A, A, (size_t)f->mesh->n_nodes * sizeof *f->A);
    return VC_OK;
}

/* ------------------------------------------------------------- boundary set-up */

/* Mark the A = 0 nodes from the tags; pin one node when nothing else fixes the
 * constant (Neumann and open boundaries only: A is defined up to a constant). */
void vc_fem_mark_fixed(vc_fem *f)
{
    const vc_mesh *m = f->mesh;
    memset(f->fixed, 0, (size_t)m->n_nodes);
    int any = 0, far_node = -1;
    for (int k = 0; k < m->n_edges; k++) {
        int tag = m->edge_tag[k];
        if (tag < VC_BND_SYM_X || tag > VC_BND_FAR)
            continue;
        if (tag == VC_BND_FAR && far_node < 0)
            far_node = m->edge[2 * k];
        if (f->bc[tag] == VC_FEM_BC_DIRICHLET) {
            f->fixed[m->edge[2 * k]] = 1;
            f->fixed[m->edge[2 * k + 1]] = 1;
            any = 1;
        }
    }
    f->pinned = -1;
    if (!any) {
        f->pinned = far_node >= 0 ? far_node : 0;
        f->fixed[f->pinned] = 1;
    }
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int find_pos(const vc_fem *f, int i, int j)
{
    if (i > j) {
        int t = i;
        i = j;
        j = t;
    }
    int lo = f->colptr[j], hi = f->colptr[j + 1] - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (f->rowind[mid] == i)
            return mid;
        if (f->rowind[mid] < i)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}


/* The scatter map of every element; 0, or -1 when an element's pair is not in the
 * pattern (a moved mesh outside the pairs it was built for). */
static int build_scatter(vc_fem *f)
{
    const vc_mesh *m = f->mesh;
    int bad = 0;
    for (int e = 0; e < m->n_tri; e++) {
        const int *t = m->tri + 3 * e;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                int pos = a <= b ? find_pos(f, t[a], t[b]) : -1;
                f->scatter[9 * e + 3 * a + b] = pos;
                bad |= a <= b && pos < 0;
            }
    }
    return bad ? -1 : 0;
}

vc_status vc_fem_set_extra_pairs(vc_fem *f, const int *pairs, int n, vc_error *err)
{
    for (int k = 0; k < n; k++)
        if (pairs[2 * k] < 0 || pairs[2 * k + 1] < 0 || pairs[2 * k] >= f->mesh->n_nodes ||
            pairs[2 * k + 1] >= f->mesh->n_nodes || pairs[2 * k] > pairs[2 * k + 1])
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "extra pair %d (%d, %d) is not i <= j "
                                "within the %d nodes", k, pairs[2 * k], pairs[2 * k + 1],
                                f->mesh->n_nodes);
    int *p = malloc(2 * (size_t)(n > 0 ? n : 1) * sizeof *p);
    if (!p)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (extra pairs)");
    memcpy(p, pairs, 2 * (size_t)n * sizeof *p);
    free(f->extra);
    f->extra = p;
    f->n_extra = n;
    drop_pattern(f); /* the next solve builds and analyses the wider pattern */
    return VC_OK;
}

vc_status vc_fem_mesh_moved(vc_fem *f, vc_error *err)
{
    vc_status st = elem_geometry(f, err);
    if (st == VC_OK && f->gc) {
        free(f->gc);
        f->gc = NULL;
        st = vc_fem_axi_init(f, err);
    }
    if (st != VC_OK)
        return st;
    vc_error ignored; /* a locator that cannot follow (another triangle count) is rebuilt */
    if (f->loc && vc_mesh_locator_update(f->loc, f->mesh, &ignored) != VC_OK)
        vc_mesh_locator_free(&f->loc);
    if (f->sp && build_scatter(f) != 0) {
        drop_pattern(f);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "fem: the moved mesh couples nodes outside the pattern (extra pairs "
                            "missing)");
    }
    return VC_OK;
}

/* Pattern: for each column j the rows i <= j of every element and of the open
 * block; sorted and deduplicated through per-column buckets. */
vc_status vc_fem_pattern_build(vc_fem *f, vc_error *err)
{
    const vc_mesh *m = f->mesh;
    int n = m->n_nodes, want_open = f->bc[VC_BND_FAR] == VC_FEM_BC_OPEN;
    vc_status st = VC_OK;
    int *cnt = NULL, *start = NULL, *rows = NULL;
    drop_pattern(f);
    if (want_open && (st = vc_fem_open_build(f, err)) != VC_OK)
        return st;
    size_t per = (size_t)n + 6 * (size_t)m->n_tri +
                 (size_t)f->n_open * (size_t)(f->n_open + 1) / 2 + (size_t)f->n_extra;
    if (per > 0x7fffffffU)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh too large for int indices");
    cnt = calloc((size_t)n + 1, sizeof *cnt);
    start = malloc(((size_t)n + 1) * sizeof *start);
    rows = malloc(per * sizeof *rows);
    f->colptr = malloc(((size_t)n + 1) * sizeof *f->colptr);
    f->scatter = malloc(9 * (size_t)m->n_tri * sizeof *f->scatter);
    if (!cnt || !start || !rows || !f->colptr || !f->scatter) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (pattern)");
        goto done;
    }
#define EACH_PAIR(BODY)                                                                    \
    for (int j_ = 0; j_ < n; j_++) {                                                       \
        int i = j_, j = j_;                                                                \
        BODY;                                                                              \
    }                                                                                      \
    for (int e = 0; e < m->n_tri; e++) {                                                   \
        const int *t = m->tri + 3 * e;                                                     \
        for (int a = 0; a < 3; a++)                                                        \
            for (int b = a + 1; b < 3; b++) {                                              \
                int i = t[a] < t[b] ? t[a] : t[b], j = t[a] < t[b] ? t[b] : t[a];          \
                BODY;                                                                      \
            }                                                                              \
    }                                                                                      \
    for (int a = 0; a < f->n_open; a++)                                                    \
        for (int b = a + 1; b < f->n_open; b++) {                                          \
            int na = f->open_node[a], nb = f->open_node[b];                                \
            int i = na < nb ? na : nb, j = na < nb ? nb : na;                              \
            BODY;                                                                          \
        }                                                                                  \
    for (int k_ = 0; k_ < f->n_extra; k_++) {                                              \
        int i = f->extra[2 * k_], j = f->extra[2 * k_ + 1];                                \
        BODY;                                                                              \
    }
    EACH_PAIR(cnt[j]++; (void)i)
    start[0] = 0;
    for (int j = 0; j < n; j++)
        start[j + 1] = start[j] + cnt[j];
    memcpy(cnt, start, ((size_t)n + 1) * sizeof *cnt);
    EACH_PAIR(rows[cnt[j]++] = i)
#undef EACH_PAIR
    /* sort and deduplicate each column in place, compacting */
    int nnz = 0;
    f->colptr[0] = 0;
    for (int j = 0; j < n; j++) {
        int b0 = start[j], b1 = start[j + 1];
        qsort(rows + b0, (size_t)(b1 - b0), sizeof *rows, cmp_int);
        for (int k = b0; k < b1; k++)
            if (k == b0 || rows[k] != rows[k - 1])
                rows[nnz++] = rows[k];
        f->colptr[j + 1] = nnz;
    }
    f->rowind = realloc(rows, (size_t)(nnz > 0 ? nnz : 1) * sizeof *rows);
    if (!f->rowind) {
        f->rowind = rows;
    }
    rows = NULL;
    build_scatter(f);
    if (f->n_open) {
        size_t no = (size_t)f->n_open;
        f->open_pos = malloc(no * no * sizeof *f->open_pos);
        if (!f->open_pos) {
            st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (open boundary)");
            goto done;
        }
        for (int a = 0; a < f->n_open; a++)
            for (int b = 0; b < f->n_open; b++) {
                int na = f->open_node[a], nb = f->open_node[b];
                f->open_pos[(size_t)a * no + (size_t)b] = na <= nb ? find_pos(f, na, nb) : -1;
            }
    }
    st = vc_fem_sparse_new(n, f->colptr, f->rowind, &f->sp, err);
    if (st == VC_OK)
        f->pattern_open = want_open;
done:
    free(rows);
    free(start);
    free(cnt);
    if (st != VC_OK)
        drop_pattern(f);
    return st;
}
