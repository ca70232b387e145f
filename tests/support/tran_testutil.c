/* tran_testutil.c - the transient tests' plant and controller (tran_testutil.h). */
#include "tran_testutil.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

void vc_test_tran_perfect(vc_tran_params *p, vc_fw_params *fw)
{
    vc_tran_params_default(p);
    p->r_ref_ohm = 10;
    p->alpha_per_K = 0;
    p->l_H = 10e-3;
    p->kf_N_per_A = 35;
    p->mass_kg = 0.05;
    p->dead_time_s = 0;
    p->adc_bits = 0;
    p->noise_m = 0;
    p->turns = 200;
    p->bundle_area_m2 = 40e-6;
    memset(fw, 0, sizeof *fw);
    fw->kf_N_per_A = 35;
    fw->r_ohm = 10;
    fw->l_H = 10e-3;
    fw->mass_kg = 0.05;
    fw->g_m_per_s2 = p->g_m_per_s2;
    fw->supply_V = p->supply_V;
    fw->current_max_A = 2;
    fw->sample_period_s = 1.0 / p->sample_rate_Hz;
    fw->update_period_s = 1.0 / p->update_rate_Hz;
    fw->window = 23;
    fw->filter = VC_FW_FILTER_LR;
    assert_int_equal(vc_fw_lr_weights(23, 2, fw->sample_period_s, fw->lr_wx, fw->lr_wv, fw->lr_wa), 0);
    fw->law = VC_FW_LAW_ZOH;
    /* the ZOH law's current decay over one update, e^{-T R / L} (docs/firmware.md) */
    fw->zoh_E = exp(-fw->update_period_s * fw->r_ohm / fw->l_H);
}
