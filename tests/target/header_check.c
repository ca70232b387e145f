/* header_check.c - the header is the contract: a design's actuator_params.h and vc_fw.h
 * compile for the Cortex-M4F with VC_FW_REAL=float under -Wall -Wextra -Werror
 * -Wdouble-promotion, so no silent double arithmetic (software-emulated on the M4)
 * hides in what the firmware includes. With -DFWT_SILENT_DOUBLE the same file holds
 * one such promotion, and `make target` checks that the compile then fails. */
#include "actuator_params.h"
#include "vc_fw.h"

static const vc_fw_params P = VC_FW_PARAMS_INIT;

vc_fw_real fwt_header_check(void);
vc_fw_real fwt_header_check(void)
{
    /* touch every scalar so each is used as the loop's type */
    vc_fw_real s = P.kf_N_per_A + P.r_ohm + P.l_H + P.mass_kg + P.g_m_per_s2 + P.supply_V +
                   P.current_max_A + P.dead_comp + P.sample_period_s + P.update_period_s +
                   P.adc_lsb_V + P.hall_k_per_V + P.hall_x0_m + P.hall_gain_m_per_V +
                   P.zoh_E + P.kal_r_m2 + P.kfx_y0_m + P.kfx_dy_m;
    for (int j = 0; j < P.window && j < VC_FW_MAX_WINDOW; j++)
        s += P.lr_wx[j] + P.lr_wv[j] + P.lr_wa[j];
#ifdef FWT_SILENT_DOUBLE
    s = s * 0.5; /* float promoted to double: -Wdouble-promotion must refuse this */
#endif
    return s;
}
