/* tran_testutil.h - the plant and controller the transient tests share (test_transient,
 * test_tran_out). */
#ifndef VC_TRAN_TESTUTIL_H
#define VC_TRAN_TESTUTIL_H

#include "firmware/vc_fw.h"
#include "transient/transient.h"

/* A plant and an identical controller: R 10 ohm, L 10 mH, Kf 35 N/A, 50 g, 200 turns on
 * 40 mm^2; ideal noiseless sensors, no dead time, copper at constant R (alpha 0), no
 * update delay (delay_s 0); the controller's ZOH law with the 23-sample degree-2
 * regression, 2 A. A test sets what differs (delay, trace) after. */
void vc_test_tran_perfect(vc_tran_params *p, vc_fw_params *fw);

#endif
