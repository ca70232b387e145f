/* fem_testmesh.c - structured meshes for the fem tests. */
#include "tests/support/fem_testmesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static vc_mesh *alloc_mesh(int nn, int nt, int ne, const vc_region *regions, int nr)
{
    vc_mesh *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->xy = malloc(2 * (size_t)nn * sizeof *m->xy);
    m->tri = malloc(3 * (size_t)nt * sizeof *m->tri);
    m->tri_region = malloc((size_t)nt * sizeof *m->tri_region);
    m->edge = malloc(2 * (size_t)(ne > 0 ? ne : 1) * sizeof *m->edge);
    m->edge_tag = malloc((size_t)(ne > 0 ? ne : 1) * sizeof *m->edge_tag);
    m->region = malloc((size_t)nr * sizeof *m->region);
    if (!m->xy || !m->tri || !m->tri_region || !m->edge || !m->edge_tag || !m->region) {
        vc_test_mesh_free(&m);
        return NULL;
    }
    memcpy(m->region, regions, (size_t)nr * sizeof *m->region);
    m->n_regions = nr;
    m->min_angle_deg = 45.0;
    return m;
}

void vc_test_mesh_free(vc_mesh **m)
{
    if (!m || !*m)
        return;
    free((*m)->xy);
    free((*m)->tri);
    free((*m)->tri_region);
    free((*m)->edge);
    free((*m)->edge_tag);
    free((*m)->region);
    free(*m);
    *m = NULL;
}

void vc_test_linspace(double *out, double a, double b, int n)
{
    for (int i = 0; i < n; i++)
        out[i] = a + (b - a) * (double)i / (double)(n - 1);
}

static void add_tri(vc_mesh *m, int a, int b, int c, vc_test_region_fn rf, void *user)
{
    double *p = m->xy;
    double twoA = (p[2 * b] - p[2 * a]) * (p[2 * c + 1] - p[2 * a + 1]) -
                  (p[2 * c] - p[2 * a]) * (p[2 * b + 1] - p[2 * a + 1]);
    int *t = m->tri + 3 * m->n_tri;
    t[0] = a;
    t[1] = twoA > 0 ? b : c;
    t[2] = twoA > 0 ? c : b;
    double cx = (p[2 * a] + p[2 * b] + p[2 * c]) / 3.0;
    double cy = (p[2 * a + 1] + p[2 * b + 1] + p[2 * c + 1]) / 3.0;
    m->tri_region[m->n_tri++] = rf(cx, cy, user);
}

vc_mesh *vc_test_mesh_grid(const double *xs, int nx, const double *ys, int ny,
                           const int tag[4], const vc_region *regions, int n_regions,
                           vc_test_region_fn region_of, void *user)
{
    int nn = nx * ny, nt = 2 * (nx - 1) * (ny - 1), ne = 2 * (nx - 1) + 2 * (ny - 1);
    vc_mesh *m = alloc_mesh(nn, nt, ne, regions, n_regions);
    if (!m)
        return NULL;
    m->n_nodes = nn;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            m->xy[2 * (j * nx + i)] = xs[i];
            m->xy[2 * (j * nx + i) + 1] = ys[j];
        }
    for (int j = 0; j + 1 < ny; j++)
        for (int i = 0; i + 1 < nx; i++) {
            int a = j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
            if ((i + j) % 2 == 0) {
                add_tri(m, a, b, c, region_of, user);
                add_tri(m, a, c, d, region_of, user);
            } else {
                add_tri(m, a, b, d, region_of, user);
                add_tri(m, b, c, d, region_of, user);
            }
        }
    int k = 0;
    for (int i = 0; i + 1 < nx; i++) { /* bottom, top */
        if (tag[0]) {
            m->edge[2 * k] = i, m->edge[2 * k + 1] = i + 1, m->edge_tag[k++] = tag[0];
        }
        if (tag[2]) {
            m->edge[2 * k] = (ny - 1) * nx + i, m->edge[2 * k + 1] = (ny - 1) * nx + i + 1;
            m->edge_tag[k++] = tag[2];
        }
    }
    for (int j = 0; j + 1 < ny; j++) { /* left, right */
        if (tag[3]) {
            m->edge[2 * k] = j * nx, m->edge[2 * k + 1] = (j + 1) * nx, m->edge_tag[k++] = tag[3];
        }
        if (tag[1]) {
            m->edge[2 * k] = j * nx + nx - 1, m->edge[2 * k + 1] = (j + 1) * nx + nx - 1;
            m->edge_tag[k++] = tag[1];
        }
    }
    m->n_edges = k;
    return m;
}

vc_mesh *vc_test_mesh_disc(double R, int K, const vc_region *regions, int n_regions,
                           vc_test_region_fn region_of, void *user)
{
    int nn = 1 + 3 * K * (K + 1), nt = 6 * K * K, ne = 6 * K;
    vc_mesh *m = alloc_mesh(nn, nt, ne, regions, n_regions);
    if (!m)
        return NULL;
    m->xy[0] = m->xy[1] = 0.0;
    /* ring k starts at node 1 + 3 k (k - 1) */
    for (int k = 1; k <= K; k++) {
        int s0 = 1 + 3 * k * (k - 1);
        for (int j = 0; j < 6 * k; j++) {
            double th = 2.0 * M_PI * (double)j / (double)(6 * k), r = R * (double)k / (double)K;
            m->xy[2 * (s0 + j)] = r * cos(th);
            m->xy[2 * (s0 + j) + 1] = r * sin(th);
        }
    }
    m->n_nodes = nn;
    for (int k = 1; k <= K; k++) {
        int so = 1 + 3 * k * (k - 1), si = k > 1 ? 1 + 3 * (k - 1) * (k - 2) : 0;
        int no = 6 * k, ni = k > 1 ? 6 * (k - 1) : 1;
        for (int s = 0; s < 6; s++) {
            for (int j = 0; j < k; j++) {
                int o0 = so + (s * k + j) % no, o1 = so + (s * k + j + 1) % no;
                int i0 = k > 1 ? si + (s * (k - 1) + j) % ni : 0;
                add_tri(m, o0, o1, i0, region_of, user);
                if (j + 1 < k) {
                    int i1 = si + (s * (k - 1) + j + 1) % ni;
                    add_tri(m, i0, o1, i1, region_of, user);
                }
            }
        }
    }
    int so = 1 + 3 * K * (K - 1);
    for (int j = 0; j < 6 * K; j++) {
        m->edge[2 * j] = so + j;
        m->edge[2 * j + 1] = so + (j + 1) % (6 * K);
        m->edge_tag[j] = VC_BND_FAR;
    }
    m->n_edges = 6 * K;
    return m;
}
