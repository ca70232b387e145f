/* json.h - a number into a cJSON object as every JSON output of vcoil writes one: the
 * value when finite, else null (JSON has no inf or nan; docs/architecture.md,
 * "Command line"). */
#ifndef VC_JSON_H
#define VC_JSON_H

#include <cjson/cJSON.h>

void vc_json_num(cJSON *obj, const char *key, double v);

#endif
