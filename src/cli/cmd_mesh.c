/* cmd_mesh.c - `vcoil mesh DESIGN -o FILE.msh`: the cross-section mesh. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil mesh DESIGN -o FILE.msh [--vtk F.vtu] [--symmetry quarter|half|full]\n"
    "                  [--position X] [--set S.K=V]... [--json]\n"
    "Meshes the actuator cross-section with CGAL (constrained Delaunay refinement, graded\n"
    "towards the gap and the magnet corners) and writes Gmsh 2.2 (and VTK with --vtk).\n"
    "--position X   coil displacement along +y (half and full models), e.g. 3mm\n";

typedef struct {
    const char *out, *vtk;
    int symmetry;
    double position;
} mesh_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    mesh_opts *o = user;
    if (strcmp(name, "-o") == 0)
        o->out = value;
    else if (strcmp(name, "--vtk") == 0)
        o->vtk = value;
    else if (strcmp(name, "--symmetry") == 0)
        return vc_cli_symmetry(value, &o->symmetry);
    else if (strcmp(name, "--position") == 0)
        return vc_cli_quantity(name, value, VC_DIM_LENGTH, &o->position);
    return 0;
}

int vc_cli_mesh(int argc, char **argv)
{
    static const char *const own[] = {"-o", "--vtk", "--symmetry", "--position", NULL};
    vc_cli_common c;
    mesh_opts o = {NULL, NULL, -1, 0};
    const vc_cli_cmd cmd = {USAGE, own, NULL, on_opt, 1, 1, &o.out};
    vc_design_file *df = NULL;
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, &df);
    if (rc != VC_CLI_GO_ON)
        return rc;
    const char *const out_names[] = {"-o", "--vtk"};
    const char *const outs[] = {o.out, o.vtk};
    if ((rc = vc_cli_distinct_outputs(out_names, outs, 2)) != 0) {
        vc_design_free(&df);
        return rc;
    }
    vc_error ek; /* the flat cross-section only: the device layer's table */
    vc_error_clear(&ek);
    if (vc_device_supports(df->d.actuator.kind, "mesh", &ek) != VC_OK) {
        rc = vc_cli_fail_design(&ek, c.pos[0]);
        vc_design_free(&df);
        return rc;
    }
    vc_app_mesh_opts mo = {o.out, o.vtk, o.symmetry, o.position};
    vc_app_mesh_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_app_mesh(&df->d, c.pos[0], &mo, &r, &err);
    vc_design_free(&df);
    if (st != VC_OK) {
        vc_app_mesh_free(&r);
        return vc_cli_fail(&err);
    }
    vc_app_mesh_render_text(vc_cli_text(&c), c.pos[0], &mo, &r);
    rc = c.json ? vc_cli_print_json(vc_app_mesh_render_json(&r)) : VC_EXIT_OK;
    vc_app_mesh_free(&r);
    return rc;
}
