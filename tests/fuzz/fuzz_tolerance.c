/* fuzz_tolerance.c - libFuzzer harness: a study's tolerance file (study.c through
 * core/fileio's text reader): any bytes give VC_OK with at most the maximum count of
 * variables, each a known design key with a valid distribution, or an error. */
#include <math.h>
#include <stdint.h>

#include "app/app.h"
#include "core/guard.h"
#include "fuzz_file.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char dir[512], path[600];
    if (!dir[0] && (vc_fuzz_dir(dir, sizeof dir) != 0 ||
                    snprintf(path, sizeof path, "%s/tolerances.ini", dir) < 0))
        abort();
    if (vc_fuzz_write(path, data, size) != 0)
        return 0;
    vc_study_var v[VC_STUDY_MAX_VARS];
    int n = 0;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_read_tolerances(path, v, &n, VC_STUDY_MAX_VARS, &err) == VC_OK) {
        if (n < 0 || n > VC_STUDY_MAX_VARS)
            abort();
        for (int k = 0; k < n; k++)
            if (v[k].index < 0 || (v[k].dist == VC_STUDY_NORMAL && !(v[k].b >= 0)) ||
                (v[k].dist == VC_STUDY_UNIFORM && !(v[k].b >= v[k].a)))
                abort();
    }
    vc_guard_reset_inputs();
    return 0;
}
