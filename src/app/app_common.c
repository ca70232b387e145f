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
    return vc_device_round_geom_check(d, err);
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
