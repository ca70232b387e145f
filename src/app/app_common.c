/* app_common.c - what the commands share: finite JSON numbers (core/json.h) and struct
 * fields, text figures, stroke limits. */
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

const char *vc_app_limit_mm(char *buf, size_t size, double x_m)
{
    if (isnan(x_m))
        snprintf(buf, size, "beyond the sweep");
    else
        snprintf(buf, size, "%+.3f mm", x_m * 1e3);
    return buf;
}
