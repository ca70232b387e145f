/* app_common.c - what the commands share: finite JSON numbers (core/json.h) and struct
 * fields, sweep values, in-memory overrides (core/design.h), profiles from a path or a
 * built-in kind (the device's), the round geometry's triangle bound, text figures. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "app/app.h"
#include "core/consts.h"
#include "core/csv.h"
#include "core/json.h"

void vc_app_json_num(cJSON *obj, const char *key, double v)
{
    vc_json_num(obj, key, v);
}

void vc_app_json_fields(cJSON *obj, const void *base, const vc_app_json_field *f, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        const char *p = (const char *)base + f[k].offset;
        double v;
        if (f[k].is_int) {
            int iv;
            memcpy(&iv, p, sizeof iv);
            v = iv;
        } else {
            memcpy(&v, p, sizeof v);
        }
        vc_app_json_num(obj, f[k].key, f[k].scale != 0.0 ? v * f[k].scale : v);
    }
}

double vc_app_sweep_value(const vc_app_sweep *sw, int i)
{
    double v = sw->steps == 1 ? sw->from : sw->from + (sw->to - sw->from) * i / (sw->steps - 1);
    return sw->is_int ? floor(v + 0.5) : v;
}

double vc_app_sweep_display(const vc_app_sweep *sw, double v_si)
{
    return (v_si - sw->unit_offset) / sw->unit_scale;
}

/* The in-memory design helpers are core's (core/design.h); the commands' names. */
vc_status vc_app_design_set_value(vc_design_file *df, int index, double v_si, int set_index,
                                  vc_error *err)
{
    return vc_design_set_value(df, index, v_si, set_index, err);
}

vc_status vc_app_get_profile(const char *spec, const char *action, vc_profile **out, vc_error *err)
{
    return vc_device_get_profile(spec, action, out, err);
}

vc_status vc_app_round_geom_check(const vc_design *d, vc_error *err)
{
    vc_axi_geom g;
    double gap_z, gap_r[2];
    vc_status st = vc_mesh_axi_geom_from_design(d, 0, &g, &gap_z, gap_r, err);
    if (st != VC_OK)
        return st;
    /* as the planar bound (vc_device_mesh_geom): no triangle is larger than the equilateral
     * sqrt(3)/4 h^2 of its region's edge bound h (times fem.size_scale), so each piece's
     * area over that bounds its count from below; with grading every edge in the pieces'
     * bounding box is also at most h_air (its grade source, mesh/geometry_round.c), which
     * bounds the box's air (named fem.h_air) and caps the pieces' h */
    vc_mesh_opts mo;
    vc_device_mesh_opts(d, &mo);
    static const char *const KEY[] = {"fem.h_air", "fem.h_magnet", "fem.h_iron", "fem.h_gap"};
    double n[4] = {0}, sc = mo.size_scale, lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    double ha = g.h_air * sc, a_pieces = 0;
    int graded = g.grading > 0 && ha > 0;
    for (int k = 0; k < g.n_pieces; k++) {
        const vc_axi_piece *p = &g.piece[k];
        int disc = p->shape == VC_AXI_DISC;
        double a = disc ? 0.5 * 3.14159265 * p->rect_m[2] * p->rect_m[2]
                        : (p->rect_m[2] - p->rect_m[0]) * (p->rect_m[3] - p->rect_m[1]);
        double h = p->region.h_max_m * sc;
        int kind = (int)p->region.kind;
        if (kind > 0 && kind < 4 && h > 0) {
            int capped = graded && ha < h; /* then fem.h_air sets it */
            h = capped ? ha : h;
            n[capped ? 0 : kind] += a / (0.4330127 * h * h);
            a_pieces += a;
        }
        double box[4] = {disc ? 0 : p->rect_m[0], disc ? p->rect_m[1] - p->rect_m[2] : p->rect_m[1],
                         disc ? p->rect_m[2] : p->rect_m[2], disc ? p->rect_m[1] + p->rect_m[2] : p->rect_m[3]};
        lo[0] = fmin(lo[0], box[0]);
        lo[1] = fmin(lo[1], box[1]);
        hi[0] = fmax(hi[0], box[2]);
        hi[1] = fmax(hi[1], box[3]);
    }
    if (graded && g.n_pieces > 0)
        n[0] += fmax(0, (hi[0] - lo[0]) * (hi[1] - lo[1]) - a_pieces) / (0.4330127 * ha * ha);
    int wi = 0;
    for (int k = 1; k < 4; k++)
        if (n[k] > n[wi])
            wi = k;
    /* no mesh reaches that bound: Delaunay refinement to a longest-edge bound leaves
     * triangles of 1/2.4-1/3.1 of the equilateral's area (measured on round_vca and
     * round_msl, size_scale 0.3-1, uniform or graded h: count / bound 2.42-3.10), so twice
     * the bound is still below every measured count; the bound alone let size_scale = 0.05
     * (1.5e6 against 4.6e6 meshed) mesh for a minute to the cap (issue 27) */
    double total = n[0] + n[1] + n[2] + n[3], about = 2 * total;
    if (!(about <= mo.max_triangles))
        return vc_error_set(err, VC_ERR_INPUT, KEY[wi], 0,
                            "the mesh would need at least %.3g triangles by area, about %.3g at the "
                            "mesher's density (it stops at %d): %s is too fine for this geometry "
                            "(or raise fem.size_scale)",
                            total, about, mo.max_triangles, KEY[wi]);
    return VC_OK;
}

const char *vc_app_fmt(char *buf, size_t size, const char *fmt, double v, const char *none)
{
    if (isfinite(v)) {
        snprintf(buf, size, fmt, v);
        return buf;
    }
    int width = fmt[0] == '%' ? atoi(fmt + 1) : 0; /* "%10.4f" -> 10 */
    snprintf(buf, size, "%*s", width, none);
    return buf;
}
