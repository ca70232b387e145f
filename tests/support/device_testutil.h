/* device_testutil.h - the device set-up the plant-table tests share (test_large_signal). */
#ifndef VC_DEVICE_TESTUTIL_H
#define VC_DEVICE_TESTUTIL_H

#include "core/design.h"
#include "device/device.h"

/* The device of design d with the default options (the FEM at rest); fails the test,
 * with the device's message, when it cannot be built. */
vc_device *vc_test_device(const vc_design *d);

#endif
