/* cli_geom.c - the mesh geometry of a design (now in the library: mesh/mesh_design.c). */
#include "cli/cli.h"

vc_status vc_cli_mesh_geom(const vc_design *d, double position_m, int symmetry,
                           vc_mesh_geom *g, vc_error *err)
{
    return vc_mesh_geom_from_design(d, position_m, symmetry, g, err);
}
