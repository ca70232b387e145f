/* fuzz_action.c - libFuzzer harness: an action file (profiles/action_params.c through
 * core/fileio's text reader and core/ini_read): an accepted file validates. */
#include <stdint.h>

#include "core/guard.h"
#include "fuzz_file.h"
#include "profiles/action.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char dir[512], path[600];
    if (!dir[0] && (vc_fuzz_dir(dir, sizeof dir) != 0 ||
                    snprintf(path, sizeof path, "%s/action.ini", dir) < 0))
        abort();
    if (vc_fuzz_write(path, data, size) != 0)
        return 0;
    vc_action_params p;
    vc_action_params_default(&p);
    vc_error err;
    vc_error_clear(&err);
    if (vc_action_load(path, &p, &err) == VC_OK && vc_action_validate(&p, &err) != VC_OK)
        abort(); /* what loads is a valid action */
    vc_guard_reset_inputs();
    return 0;
}
