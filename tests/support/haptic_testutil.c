/* haptic_testutil.c - the haptic tests' runs (haptic_testutil.h). */
#include "haptic_testutil.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

vc_test_haptic_work vc_test_haptic_run_work(const vc_design *d, const vc_haptic_opts *o)
{
    vc_haptic_result r;
    vc_error err;
    vc_error_clear(&err);
    if (vc_haptic_run(d, o, &r, &err) != VC_OK)
        fail_msg("haptic: %s", err.msg);
    vc_test_haptic_work w = {r.W_dev_J, r.W_key_J, r.W_ref_J, r.fw.po_damping_max_N_s_per_m,
                             r.n_saturated};
    vc_haptic_free(&r);
    return w;
}
