/* fuzz_shard.c - libFuzzer harness: `study merge` of one shard (study_out.c): any
 * study.csv is merged (every point once, the layout checked) or refused, never read
 * past its arrays. */
#include <stdint.h>

#include "app/app.h"
#include "core/guard.h"
#include "fuzz_file.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char dir[512], shard[600], path[700], out[600];
    if (!dir[0]) {
        if (vc_fuzz_dir(dir, sizeof dir) != 0)
            abort();
        snprintf(shard, sizeof shard, "%s/shard", dir);
        snprintf(out, sizeof out, "%s/merged", dir);
        snprintf(path, sizeof path, "%s/study.csv", shard);
        char cmd[800];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s'", shard);
        if (system(cmd) != 0)
            abort();
    }
    if (vc_fuzz_write(path, data, size) != 0)
        return 0;
    const char *dirs[1] = {shard};
    vc_study_result r;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_merge(dirs, 1, out, &r, &err) == VC_OK &&
        (r.n_rows != r.n_points || r.n_vars < 1 || r.n_vars > VC_STUDY_MAX_VARS))
        abort();
    vc_study_free(&r);
    vc_guard_reset_inputs();
    return 0;
}
