/* device_testutil.c - the device tests' set-ups (device_testutil.h). */
#include "device_testutil.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

vc_device *vc_test_device(const vc_design *d)
{
    vc_device *dev = NULL;
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    vc_error err;
    vc_error_clear(&err);
    if (vc_device_new(d, &dop, &dev, &err) != VC_OK)
        fail_msg("device: %s", err.msg);
    return dev;
}
