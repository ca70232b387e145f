/* app_mesh.c - the cross-section mesh of a design (CGAL, mesh/) written as Gmsh 2.2
 * and, optionally, VTK. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "app/app.h"
#include "core/fileio.h"

vc_status vc_app_mesh(const vc_design *d, const char *design, const vc_app_mesh_opts *o,
                      vc_app_mesh_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_status st = vc_device_mesh_geom(d, o->position_m, o->symmetry, &r->g, err);
    if (st == VC_OK)
        st = vc_geom_build(&r->g, &r->pslg, err);
    vc_mesh_opts mo;
    vc_device_mesh_opts(d, &mo);
    if (st == VC_OK)
        st = vc_mesh_generate(r->pslg, &mo, &r->m, err);
    if (st == VC_OK && vc_file_same(o->out, design))
        st = vc_error_set(err, VC_ERR_INPUT, o->out, 0, "refusing to overwrite the design");
    if (st == VC_OK)
        st = vc_mesh_write_msh(r->m, o->out, err);
    if (st == VC_OK && o->vtk)
        st = vc_mesh_write_vtu(r->m, o->vtk, NULL, NULL, NULL, NULL, err);
    return st;
}

void vc_app_mesh_render_text(FILE *hum, const char *design, const vc_app_mesh_opts *o,
                             const vc_app_mesh_result *r)
{
    const vc_mesh *m = r->m;
    fprintf(hum, "%s model of %s: %d nodes, %d triangles, %d boundary edges, min angle %.2f deg, "
                 "%.3f s (%.0f triangles/s)\n",
            vc_symmetry_str(r->g.symmetry), design, m->n_nodes, m->n_tri, m->n_edges,
            m->min_angle_deg, m->mesh_s, m->n_tri / fmax(m->mesh_s, 1e-9));
    for (int k = 0; k < m->n_regions; k++) {
        int nt = 0;
        for (int t = 0; t < m->n_tri; t++)
            nt += m->tri_region[t] == k;
        fprintf(hum, "  region %-20s %-7s %7d triangles\n", m->region[k].name,
                vc_region_kind_str(m->region[k].kind), nt);
    }
    fprintf(hum, "wrote %s%s%s\n", o->out, o->vtk ? " and " : "", o->vtk ? o->vtk : "");
}

cJSON *vc_app_mesh_render_json(const vc_app_mesh_result *r)
{
    const vc_mesh *m = r->m;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "symmetry", vc_symmetry_str(r->g.symmetry));
    cJSON_AddNumberToObject(j, "nodes", m->n_nodes);
    cJSON_AddNumberToObject(j, "triangles", m->n_tri);
    cJSON_AddNumberToObject(j, "boundary_edges", m->n_edges);
    vc_app_json_num(j, "min_angle_deg", m->min_angle_deg);
    vc_app_json_num(j, "mesh_s", m->mesh_s);
    cJSON *regs = cJSON_AddArrayToObject(j, "regions");
    for (int k = 0; k < m->n_regions; k++)
        cJSON_AddItemToArray(regs, cJSON_CreateString(m->region[k].name));
    return j;
}

void vc_app_mesh_free(vc_app_mesh_result *r)
{
    vc_mesh_free(&r->m);
    vc_pslg_free(&r->pslg);
}
