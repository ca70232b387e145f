/* fuzz_study_opts.c - libFuzzer harness: the study's variable options (--vary and
 * --grid specs, study.c vc_study_parse_var); the first byte picks --grid. An
 * accepted spec is a known key with a distribution its point values can be drawn
 * from (finite, in order). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    char *spec = malloc(size);
    if (!spec)
        return 0;
    memcpy(spec, data + 1, size - 1);
    spec[size - 1] = '\0';
    vc_study_var v;
    vc_error err;
    vc_error_clear(&err);
    int grid = data[0] & 1;
    if (vc_study_parse_var(spec, grid, &v, &err) == VC_OK) {
        if (v.index < 0 || (grid && (v.n < 1 || v.n > 1000)) ||
            (v.dist == VC_STUDY_LIST && (v.n < 1 || v.n > VC_STUDY_MAX_LIST)) ||
            (v.dist == VC_STUDY_NORMAL && !(v.b >= 0)))
            abort();
    }
    free(spec);
    return 0;
}
