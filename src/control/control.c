/* control.c - firmware parameters and simulated plant from a design; header export. */
#include "control/control.h"

#include <math.h>
#include <string.h>

#include "core/consts.h"
#include "profiles/profiles.h"

void vc_ctl_opts_default(vc_ctl_opts *o)
{
    memset(o, 0, sizeof *o); /* no Kf(x) table */
    o->filter = VC_FW_FILTER_LR;
    o->lr_degree = 2;
    o->kalman_q = 1e6;
    o->law = VC_FW_LAW_ZOH;
    o->dead_comp = 1;
    o->adc_fullscale_V = 3.3;
    o->hall_center_m = 0;
    o->pwm = VC_TRAN_AVERAGED;
    o->seed = 1;
}

/* The controller's Kf(x) table on the firmware's uniform grid (control.h). */
static vc_status kfx_grid(const vc_ctl_opts *o, vc_fw_params *fw, vc_error *err)
{
    fw->kfx_n = 0;
    if (o->kfx_n < 2)
        return VC_OK;
    const double *y = o->kfx_y_m, *k = o->kfx_N_per_A;
    int n = o->kfx_n;
    for (int j = 0; j < n; j++)
        if (!(k[j] > 0) || !isfinite(y[j]) || (j > 0 && !(y[j] > y[j - 1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "controller Kf(x) table point %d: y %g m, Kf %g N/A (positions "
                                "must increase, Kf be > 0)",
                                j + 1, y[j], k[j]);
    double dy = (y[n - 1] - y[0]) / (n - 1);
    int uniform = n <= VC_FW_MAX_KFX;
    for (int j = 1; j < n && uniform; j++)
        uniform = fabs(y[j] - (y[0] + j * dy)) <= 1e-9 * dy;
    int m = uniform ? n : VC_FW_MAX_KFX;
    fw->kfx_n = m;
    fw->kfx_y0_m = y[0];
    fw->kfx_dy_m = (y[n - 1] - y[0]) / (m - 1);
    for (int j = 0, seg = 0; j < m; j++) {
        if (uniform) {
            fw->kfx_N_per_A[j] = k[j];
            continue;
        }
        double yj = j == m - 1 ? y[n - 1] : y[0] + j * fw->kfx_dy_m;
        while (seg < n - 2 && y[seg + 1] < yj)
            seg++;
        fw->kfx_N_per_A[j] = k[seg] + (k[seg + 1] - k[seg]) * (yj - y[seg]) / (y[seg + 1] - y[seg]);
    }
    return VC_OK;
}

/* the words of the filter choice: (filter, regression degree) each */
static const struct { const char *name; vc_fw_filter filter; int degree; } FILTERS[] = {
    {"lr", VC_FW_FILTER_LR, 2}, {"lr1", VC_FW_FILTER_LR, 1}, {"kalman", VC_FW_FILTER_KALMAN, 2}};
static const char *const LAWS[] = {[VC_FW_LAW_ZOH] = "zoh", [VC_FW_LAW_EQ9] = "eq9"};

vc_status vc_ctl_filter_parse(const char *s, vc_ctl_opts *o, vc_error *err)
{
    for (size_t i = 0; i < sizeof FILTERS / sizeof FILTERS[0]; i++)
        if (strcmp(s, FILTERS[i].name) == 0) {
            o->filter = FILTERS[i].filter;
            if (FILTERS[i].filter == VC_FW_FILTER_LR)
                o->lr_degree = FILTERS[i].degree;
            return VC_OK;
        }
    return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--filter: '%s' is not lr, lr1 or kalman", s);
}

const char *vc_ctl_filter_str(const vc_ctl_opts *o)
{
    if (o->filter == VC_FW_FILTER_KALMAN)
        return "kalman";
    return o->lr_degree == 1 ? "lr1" : "lr";
}

vc_status vc_ctl_law_parse(const char *s, vc_fw_law *out, vc_error *err)
{
    for (int i = 0; i < (int)(sizeof LAWS / sizeof LAWS[0]); i++)
        if (strcmp(s, LAWS[i]) == 0) {
            *out = (vc_fw_law)i;
            return VC_OK;
        }
    return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--law: '%s' is not zoh or eq9", s);
}

const char *vc_ctl_law_str(vc_fw_law law)
{
    return (int)law >= 0 && (int)law < (int)(sizeof LAWS / sizeof LAWS[0]) ? LAWS[law] : "?";
}

/* A plant value the loop can run on: finite and positive, else the value's note says
 * what is missing (a round design without the FEM has no L). */
static vc_status usable(const vc_device_value *v, const char *what, const vc_device *dev,
                        vc_error *err)
{
    if (isfinite(v->value) && v->value > 0)
        return VC_OK;
    return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "actuator.kind = %s: the %s is %g (%s)",
                        vc_device_kind(dev), what, v->value, v->note);
}

vc_status vc_ctl_from_design(const vc_design *d, const vc_ctl_opts *o, vc_fw_params *fw,
                             vc_tran_params *pl, vc_error *err)
{
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.fem = 0; /* the analytic model (control.h) */
    vc_device *dev = NULL;
    vc_status st = vc_device_new(d, &dop, &dev, err);
    if (st == VC_OK)
        st = vc_ctl_from_device(dev, o, fw, pl, err);
    vc_device_free(&dev);
    return st;
}

vc_status vc_ctl_from_device(const vc_device *dev, const vc_ctl_opts *o, vc_fw_params *fw,
                             vc_tran_params *pl, vc_error *err)
{
    const vc_design *d = vc_device_design(dev);
    const vc_device_plant *p = vc_device_plant_of(dev), *c = vc_device_control(dev);
    vc_status st = VC_OK;
    static const char *const WHAT[4] = {"plant's Kf", "plant's L", "controller's Kf",
                                        "controller's L"};
    const vc_device_value *need[4] = {&p->kf_N_per_A, &p->l_H, &c->kf_N_per_A, &c->l_H};
    for (int k = 0; k < 4 && st == VC_OK; k++)
        st = usable(need[k], WHAT[k], dev, err);
    if (st != VC_OK)
        return st;

    /* the plant: the real actuator (bench values when [plant] gives them) */
    vc_tran_params_default(pl);
    pl->kf_N_per_A = p->kf_N_per_A.value;
    pl->l_H = p->l_H.value;
    pl->mass_kg = p->mass_kg.value;
    pl->r_ref_ohm = p->r_ohm.value;
    pl->t_ref_K = p->t_ref_K;
    pl->alpha_per_K = d->wire.temp_coeff_per_K;
    pl->g_m_per_s2 = VC_GRAVITY_M_PER_S2;
    pl->supply_V = d->drive.supply_V;
    pl->pwm_frequency_Hz = d->drive.pwm_frequency_Hz;
    pl->dead_time_s = d->drive.dead_time_s;
    pl->pwm = o->pwm;
    pl->r_th_K_per_W = d->thermal.r_th_K_per_W;
    pl->c_th_J_per_K = d->thermal.c_th_J_per_K;
    pl->ambient_K = d->thermal.ambient_K;
    pl->sample_rate_Hz = d->sensors.sample_rate_Hz;
    pl->noise_m = d->sensors.noise_m;
    pl->range_m = d->sensors.range_m;
    pl->adc_bits = d->sensors.adc_bits;
    pl->adc_fullscale_V = o->adc_fullscale_V;
    pl->hall_center_m = o->hall_center_m;
    pl->seed = o->seed;
    pl->update_rate_Hz = d->control.update_rate_Hz;
    pl->delay_s = d->control.delay_s;
    pl->turns = p->turns;
    pl->bundle_area_m2 = p->bundle_area_m2;

    /* the controller's beliefs (auto: the design's model, the FEM's Kf and L where it
     * ran, as the paper's eq. 9 used the model) */
    memset(fw, 0, sizeof *fw);
    fw->kf_N_per_A = c->kf_N_per_A.value;
    fw->r_ohm = c->r_ohm.value;
    fw->l_H = c->l_H.value;
    fw->mass_kg = c->mass_kg.value;
    fw->g_m_per_s2 = VC_GRAVITY_M_PER_S2;
    fw->supply_V = d->drive.supply_V;
    fw->current_max_A = d->drive.current_max_A;
    fw->dead_comp = o->dead_comp ? 2.0 * d->drive.dead_time_s * d->drive.pwm_frequency_Hz : 0.0;
    fw->sample_period_s = 1.0 / d->sensors.sample_rate_Hz;
    fw->update_period_s = 1.0 / d->control.update_rate_Hz;
    /* Hall pair of transient.h: U_f^2 - U_r^2 = 2 Vfs^2 (x - x_c)/range; k = 1/Vfs makes
     * U span +-Vfs over the range, and x = x_c + range/(2 Vfs) U */
    double vfs = o->adc_fullscale_V;
    fw->adc_lsb_V = d->sensors.adc_bits > 0 ? vfs / ldexp(1.0, d->sensors.adc_bits) : 0.0;
    fw->hall_k_per_V = 1.0 / vfs;
    fw->hall_x0_m = o->hall_center_m;
    fw->hall_gain_m_per_V = d->sensors.range_m / (2.0 * vfs);
    /* a measured map x = k_m (U_f^2 - U_r^2) + x0 (fit hall, eq. 2; k_m in m/V^2): the
     * header's k = k_m / gain keeps x = x0 + gain k (U_f^2 - U_r^2) equal to it */
    if (d->sensors.hall_k_m_per_V2 > 0) {
        fw->hall_k_per_V = d->sensors.hall_k_m_per_V2 / fw->hall_gain_m_per_V;
        fw->hall_x0_m = d->sensors.hall_x0_m;
    }
    fw->filter = (int)o->filter;
    fw->window = d->control.filter_window;
    if (vc_fw_lr_weights(fw->window, o->lr_degree, fw->sample_period_s, fw->lr_wx, fw->lr_wv,
                         fw->lr_wa) != 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "control.filter_window = %d with degree %d (expected %d..%d)",
                            fw->window, o->lr_degree, o->lr_degree + 2, VC_FW_MAX_WINDOW);
    vc_fw_kalman_matrices(fw->sample_period_s, o->kalman_q, fw->kal_F, fw->kal_Q);
    double lsb_x = d->sensors.range_m / ldexp(1.0, d->sensors.adc_bits > 0 ? d->sensors.adc_bits : 52);
    fw->kal_r_m2 = d->sensors.noise_m * d->sensors.noise_m + lsb_x * lsb_x / 12.0;
    if (!(fw->kal_r_m2 > 0))
        fw->kal_r_m2 = 1e-18;
    fw->law = (int)o->law;
    fw->zoh_E = exp(-fw->update_period_s * fw->r_ohm / fw->l_H);
    return kfx_grid(o, fw, err);
}

void vc_ctl_limits_from_design(const vc_design *d, vc_tran_limits *lim)
{
    memset(lim, 0, sizeof *lim);
    lim->voltage_peak_V = d->limits.voltage_peak_max_V > 0 ? d->limits.voltage_peak_max_V
                                                           : d->drive.supply_V;
    lim->current_peak_A = d->limits.current_peak_max_A > 0 ? d->limits.current_peak_max_A
                                                           : d->drive.current_max_A;
    lim->j_peak_A_per_m2 = d->limits.j_peak_max_A_per_m2;
    lim->j_rms_A_per_m2 = d->limits.j_rms_max_A_per_m2;
    lim->temperature_rise_K = d->limits.temperature_rise_max_K;
    lim->force_rms_error_N = d->limits.force_rms_error_max_N;
    lim->force_peak_error_N = d->limits.force_peak_error_max_N;
    lim->latency_s = 1.0 / d->control.update_rate_Hz;
}

static void def(FILE *fp, const char *name, double v, const char *comment)
{
    fprintf(fp, "#define %-28s %.17g /* %s */\n", name, v, comment);
}

static void def_array(FILE *fp, const char *name, const vc_fw_real *w, int n, const char *comment)
{
    fprintf(fp, "/* %s */\n#define %s { \\\n", comment, name);
    for (int j = 0; j < n; j++)
        fprintf(fp, "    %.17g%s%s", w[j], j + 1 < n ? "," : "", (j % 3 == 2 || j + 1 == n) ? " \\\n" : "");
    fprintf(fp, "}\n");
}

static void def_mat3(FILE *fp, const char *name, const vc_fw_real m[3][3], const char *comment)
{
    fprintf(fp, "/* %s */\n#define %s { \\\n", comment, name);
    for (int i = 0; i < 3; i++)
        fprintf(fp, "    {%.17g, %.17g, %.17g}%s \\\n", m[i][0], m[i][1], m[i][2], i < 2 ? "," : "");
    fprintf(fp, "}\n");
}

vc_status vc_ctl_header_write(FILE *fp, const vc_fw_params *fw, const vc_tran_params *pl,
                              const char *source)
{
    fprintf(fp,
            "/* actuator_params.h - parameters of the haptic key's firmware loop (src/firmware/vc_fw.h),\n"
            " * generated by `vcoil firmware` from %s. Do not edit: regenerate.\n"
            " * Every value is SI with its unit in the comment; %%.17g so doubles round-trip exactly.\n"
            " * Use: static const vc_fw_params P = VC_FW_PARAMS_INIT; vc_fw_init(&state, &P); */\n"
            "#ifndef ACTUATOR_PARAMS_H\n#define ACTUATOR_PARAMS_H\n\n",
            source ? source : "a design");
    fprintf(fp, "/* coil model the controller uses (eqs. 5, 8, 9) */\n");
    def(fp, "VC_FW_KF_N_PER_A", fw->kf_N_per_A, "N/A: force constant Kf");
    def(fp, "VC_FW_R_OHM", fw->r_ohm, "ohm: coil resistance R");
    def(fp, "VC_FW_L_H", fw->l_H, "H: coil inductance L");
    def(fp, "VC_FW_MASS_KG", fw->mass_kg, "kg: moving coil mass m (eq. 8)");
    def(fp, "VC_FW_G_M_PER_S2", fw->g_m_per_s2, "m/s2: gravity term of eq. 8");
    fprintf(fp, "\n/* drive: H-bridge, bipolar PWM, duty = (1 + u)/2 */\n");
    def(fp, "VC_FW_SUPPLY_V", fw->supply_V, "V: H-bridge supply");
    def(fp, "VC_FW_CURRENT_MAX_A", fw->current_max_A, "A: i_ref clamp (drive rating)");
    def(fp, "VC_FW_DEAD_COMP", fw->dead_comp, "1: 2 t_dead f_pwm added to |u| (0: off)");
    def(fp, "VC_FW_PWM_FREQUENCY_HZ", pl->pwm_frequency_Hz, "Hz: PWM frequency (information)");
    def(fp, "VC_FW_DEAD_TIME_S", pl->dead_time_s, "s: bridge dead time (information)");
    fprintf(fp, "\n/* rates */\n");
    def(fp, "VC_FW_SAMPLE_PERIOD_S", fw->sample_period_s, "s: sensor sampling step");
    def(fp, "VC_FW_UPDATE_PERIOD_S", fw->update_period_s, "s: control update step");
    def(fp, "VC_FW_DELAY_S", pl->delay_s, "s: computation delay budget (information)");
    fprintf(fp, "\n/* Hall pair and ADC (eq. 2): U = k (U_front^2 - U_rear^2), x = x0 + gain U.\n"
                " * x must grow as the key is pressed (front sensor nearer the magnet): the loop\n"
                " * takes F_act against the press and its back-EMF term as -Kf v (vc_fw.h). */\n");
    def(fp, "VC_FW_ADC_BITS", pl->adc_bits, "bits (information)");
    def(fp, "VC_FW_ADC_LSB_V", fw->adc_lsb_V, "V per count: U = lsb (count + 1/2)");
    def(fp, "VC_FW_HALL_K_PER_V", fw->hall_k_per_V, "1/V: k of eq. 2");
    def(fp, "VC_FW_HALL_X0_M", fw->hall_x0_m, "m: position at U = 0");
    def(fp, "VC_FW_HALL_GAIN_M_PER_V", fw->hall_gain_m_per_V, "m/V: position per volt of U");
    fprintf(fp, "\n/* velocity filter */\n");
    def(fp, "VC_FW_FILTER", fw->filter, "0 linear regression, 1 Kalman");
    def(fp, "VC_FW_WINDOW", fw->window, "samples in the regression window");
    def_array(fp, "VC_FW_LR_WX", fw->lr_wx, fw->window, "regression weights for x, oldest first (1)");
    def_array(fp, "VC_FW_LR_WV", fw->lr_wv, fw->window, "regression weights for v, oldest first (1/s)");
    def_array(fp, "VC_FW_LR_WA", fw->lr_wa, fw->window, "regression weights for a, oldest first (1/s2)");
    def_mat3(fp, "VC_FW_KAL_F", fw->kal_F, "Kalman transition over one sample (x, v, a)");
    def_mat3(fp, "VC_FW_KAL_Q", fw->kal_Q, "Kalman process noise (m2, m2/s, ...; white jerk)");
    def(fp, "VC_FW_KAL_R_M2", fw->kal_r_m2, "m2: Kalman position noise variance");
    fprintf(fp, "\n/* feed-forward law (eq. 9) */\n");
    def(fp, "VC_FW_LAW", fw->law, "0 ZOH-exact discretisation, 1 eq. 9 with a backward difference");
    def(fp, "VC_FW_ZOH_E", fw->zoh_E, "1: exp(-T R / L)");
    fprintf(fp, "\n/* Kf over the stroke: Kf(y0 + j dy), y = -x the coil's displacement along +y;\n"
                " * 0 points: the constant VC_FW_KF_N_PER_A */\n");
    def(fp, "VC_FW_KFX_N", fw->kfx_n, "points in the Kf(x) table");
    def(fp, "VC_FW_KFX_Y0_M", fw->kfx_y0_m, "m: position of the first point");
    def(fp, "VC_FW_KFX_DY_M", fw->kfx_dy_m, "m: spacing of the points");
    if (fw->kfx_n > 0)
        def_array(fp, "VC_FW_KFX", fw->kfx_N_per_A, fw->kfx_n, "Kf at the points (N/A)");
    else
        fprintf(fp, "#define VC_FW_KFX {0}\n");
    fprintf(fp,
            "\n#define VC_FW_PARAMS_INIT { \\\n"
            "    .kf_N_per_A = VC_FW_KF_N_PER_A, .r_ohm = VC_FW_R_OHM, .l_H = VC_FW_L_H, \\\n"
            "    .mass_kg = VC_FW_MASS_KG, .g_m_per_s2 = VC_FW_G_M_PER_S2, \\\n"
            "    .supply_V = VC_FW_SUPPLY_V, .current_max_A = VC_FW_CURRENT_MAX_A, \\\n"
            "    .dead_comp = VC_FW_DEAD_COMP, \\\n"
            "    .sample_period_s = VC_FW_SAMPLE_PERIOD_S, .update_period_s = VC_FW_UPDATE_PERIOD_S, \\\n"
            "    .adc_lsb_V = VC_FW_ADC_LSB_V, .hall_k_per_V = VC_FW_HALL_K_PER_V, \\\n"
            "    .hall_x0_m = VC_FW_HALL_X0_M, .hall_gain_m_per_V = VC_FW_HALL_GAIN_M_PER_V, \\\n"
            "    .filter = VC_FW_FILTER, .window = VC_FW_WINDOW, \\\n"
            "    .lr_wx = VC_FW_LR_WX, .lr_wv = VC_FW_LR_WV, .lr_wa = VC_FW_LR_WA, \\\n"
            "    .kal_F = VC_FW_KAL_F, .kal_Q = VC_FW_KAL_Q, .kal_r_m2 = VC_FW_KAL_R_M2, \\\n"
            "    .law = VC_FW_LAW, .zoh_E = VC_FW_ZOH_E, \\\n"
            "    .kfx_n = VC_FW_KFX_N, .kfx_y0_m = VC_FW_KFX_Y0_M, .kfx_dy_m = VC_FW_KFX_DY_M, \\\n"
            "    .kfx_N_per_A = VC_FW_KFX }\n\n#endif\n");
    return ferror(fp) ? VC_ERR_IO : VC_OK;
}
