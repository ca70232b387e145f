/* cmd_mesh.c - `vcoil mesh DESIGN -o FILE.msh`: the cross-section mesh. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "core/consts.h"
#include "core/fileio.h"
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
    vc_error err;
    vc_error_clear(&err);
    if (strcmp(name, "-o") == 0) {
        o->out = value;
    } else if (strcmp(name, "--vtk") == 0) {
        o->vtk = value;
    } else if (strcmp(name, "--symmetry") == 0) {
        vc_symmetry s;
        if (vc_symmetry_parse(value, &s) != VC_OK) {
            fprintf(stderr, "vcoil: error: --symmetry: '%s' is not quarter, half or full\n", value);
            return 1;
        }
        o->symmetry = (int)s;
    } else if (strcmp(name, "--position") == 0) {
        if (vc_units_parse(value, VC_DIM_LENGTH, &o->position, &err) != VC_OK) {
            fprintf(stderr, "vcoil: error: --position: %s\n", err.msg);
            return 1;
        }
    }
    return 0;
}

int vc_cli_mesh(int argc, char **argv)
{
    static const char *const own[] = {"-o", "--vtk", "--symmetry", "--position", NULL};
    vc_cli_common c;
    mesh_opts o = {NULL, NULL, -1, 0};
    int rc = vc_cli_parse(argc, argv, own, NULL, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_pos != 1 || !o.out) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    vc_design_file *df = NULL;
    rc = vc_cli_load_design(c.pos[0], &c, &df);
    if (rc)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    vc_mesh_geom g;
    vc_pslg *pslg = NULL;
    vc_mesh *m = NULL;
    vc_status st = vc_cli_mesh_geom(&df->d, o.position, o.symmetry, &g, &err);
    if (st == VC_OK)
        st = vc_geom_build(&g, &pslg, &err);
    vc_mesh_opts mo;
    vc_mesh_opts_default(&mo);
    mo.min_angle_bound_deg = df->d.fem.min_angle_rad * 180 / VC_PI;
    mo.size_scale = df->d.fem.size_scale;
    if (st == VC_OK)
        st = vc_mesh_generate(pslg, &mo, &m, &err);
    if (st == VC_OK && vc_file_same(o.out, c.pos[0]))
        st = vc_error_set(&err, VC_ERR_INPUT, o.out, 0, "refusing to overwrite the design");
    if (st == VC_OK)
        st = vc_mesh_write_msh(m, o.out, &err);
    if (st == VC_OK && o.vtk)
        st = vc_mesh_write_vtu(m, o.vtk, NULL, NULL, NULL, NULL, &err);
    if (st != VC_OK) {
        vc_mesh_free(&m);
        vc_pslg_free(&pslg);
        vc_design_free(&df);
        return vc_cli_fail(&err);
    }
    FILE *hum = c.json ? stderr : stdout;
    fprintf(hum, "%s model of %s: %d nodes, %d triangles, %d boundary edges, min angle %.2f deg, "
                 "%.3f s (%.0f triangles/s)\n",
            vc_symmetry_str(g.symmetry), c.pos[0], m->n_nodes, m->n_tri, m->n_edges,
            m->min_angle_deg, m->mesh_s, m->n_tri / fmax(m->mesh_s, 1e-9));
    for (int r = 0; r < m->n_regions; r++) {
        int nt = 0;
        for (int t = 0; t < m->n_tri; t++)
            nt += m->tri_region[t] == r;
        fprintf(hum, "  region %-20s %-7s %7d triangles\n", m->region[r].name,
                vc_region_kind_str(m->region[r].kind), nt);
    }
    fprintf(hum, "wrote %s%s%s\n", o.out, o.vtk ? " and " : "", o.vtk ? o.vtk : "");
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "symmetry", vc_symmetry_str(g.symmetry));
        cJSON_AddNumberToObject(j, "nodes", m->n_nodes);
        cJSON_AddNumberToObject(j, "triangles", m->n_tri);
        cJSON_AddNumberToObject(j, "boundary_edges", m->n_edges);
        vc_cli_json_num(j, "min_angle_deg", m->min_angle_deg);
        vc_cli_json_num(j, "mesh_s", m->mesh_s);
        cJSON *regs = cJSON_AddArrayToObject(j, "regions");
        for (int r = 0; r < m->n_regions; r++)
            cJSON_AddItemToArray(regs, cJSON_CreateString(m->region[r].name));
        vc_mesh_free(&m);
        vc_pslg_free(&pslg);
        vc_design_free(&df);
        return vc_cli_print_json(j);
    }
    vc_mesh_free(&m);
    vc_pslg_free(&pslg);
    vc_design_free(&df);
    return VC_EXIT_OK;
}
