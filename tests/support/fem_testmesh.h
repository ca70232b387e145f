/* fem_testmesh.h - hand-built meshes for the fem tests (no mesher needed). */
#ifndef VC_TEST_FEM_TESTMESH_H
#define VC_TEST_FEM_TESTMESH_H

#include "mesh/mesh.h"

/* Region of a point (the element centroid); user last. */
typedef int (*vc_test_region_fn)(double x, double y, void *user);

/* Tensor grid xs[0..nx-1] x ys[0..ny-1] (increasing), each cell split into two
 * CCW triangles (alternating diagonals). Boundary edges tagged
 * tag[0] bottom, tag[1] right, tag[2] top, tag[3] left (VC_BND_NONE: untagged).
 * regions are copied. Free with vc_test_mesh_free. */
vc_mesh *vc_test_mesh_grid(const double *xs, int nx, const double *ys, int ny,
                           const int tag[4], const vc_region *regions, int n_regions,
                           vc_test_region_fn region_of, void *user);
/* Disc of radius R centred at the origin: K rings, ring k with 6k nodes on
 * r = R k / K (so the boundary nodes lie on the circle); boundary tagged FAR. */
vc_mesh *vc_test_mesh_disc(double R, int K, const vc_region *regions, int n_regions,
                           vc_test_region_fn region_of, void *user);
void vc_test_mesh_free(vc_mesh **m);
/* n uniformly spaced points from a to b inclusive. */
void vc_test_linspace(double *out, double a, double b, int n);

#endif
