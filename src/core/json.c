/* json.c - finite JSON numbers (core/json.h). */
#include <math.h>

#include "core/json.h"

void vc_json_num(cJSON *obj, const char *key, double v)
{
    if (isfinite(v))
        cJSON_AddNumberToObject(obj, key, v);
    else
        cJSON_AddNullToObject(obj, key);
}
