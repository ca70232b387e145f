/* haptic_testutil.h - the haptic loop's runs the passivity tests share (test_haptic). */
#ifndef VC_HAPTIC_TESTUTIL_H
#define VC_HAPTIC_TESTUTIL_H

#include "core/design.h"
#include "haptic/haptic.h"

/* The energies of one haptic run of o on d (vc_haptic_run, the result freed): the work
 * of the device, of the key's bushings and of the acoustic reference on the key, the
 * passivity controller's cap and the updates the drive saturated; fails the test on an
 * error. */
typedef struct {
    double W_dev_J, W_key_J, W_ref_J;
    double po_cap_N_s_per_m;
    int n_saturated;
} vc_test_haptic_work;
vc_test_haptic_work vc_test_haptic_run_work(const vc_design *d, const vc_haptic_opts *o);

#endif
