/* header_check.c - the header is the contract: a design's actuator_params.h and vc_fw.h
 * compile for the Cortex-M4F with VC_FW_REAL=float under -Wall -Wextra -Werror
 * -Wdouble-promotion, so no silent double arithmetic (software-emulated on the M4)
 * hides in what the firmware includes. With -DFWT_SILENT_DOUBLE the same file holds
 * one such promotion, and `make target` checks that the compile then fails. With
 * -DFWT_ACTION_HEADER the action model's header (fw_action_params.h) is checked too. */
#include "actuator_params.h"
#include "vc_fw.h"
#ifdef FWT_ACTION_HEADER
#include "fw_action_params.h"
static const vc_fw_action_params A = VC_FW_ACTION_PARAMS_INIT;
#endif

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
#ifdef FWT_ACTION_HEADER
    /* the action model's scalars, and its contacts */
    s += A.Lf + A.r_cap + A.r_act + A.dip + A.w_I + A.w_md + A.w_rc + A.w_rj + A.w_Tf + A.h_m +
         A.h_I + A.h_rcom + A.h_Ls + A.h_rr + A.h_rt + A.h_blow + A.h_Tf + A.rail_gap + A.letoff +
         A.trip + A.esc_friction + A.rep_preload + A.rep_k + A.rep_free + A.rep_drop +
         A.bc_check + A.bc_gain + A.bc_engage_frac + A.bc_hold + A.bc_release + A.d_m + A.d_arm +
         A.d_engage + A.omega_eps + A.g + A.h_max_s + (vc_fw_real)A.implicit + (vc_fw_real)A.kind +
         A.pz_rk + A.pz_rb + A.pz_rl + A.pz_gap + A.pz_overhang + A.pz_ce + A.pz_edge + A.pz_mu +
         A.pz_preload + A.pz_k + A.key_m + A.key_k + A.key_c + A.key_ff;
    for (int c = 0; c < 6; c++)
        s += A.cK[c] * A.calpha[c] + (vc_fw_real)A.cp2[c];
#endif
#ifdef FWT_SILENT_DOUBLE
    s = s * 0.5; /* float promoted to double: -Wdouble-promotion must refuse this */
#endif
    return s;
}
