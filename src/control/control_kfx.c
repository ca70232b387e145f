/* control_kfx.c - the plant's Kf(x) table from a file (a `vcoil fem --stroke` or
 * `fit kfx` CSV) and the one a design names in plant.kfx (docs/transient.md); one
 * transient check of a profile on a device with such a table (vc_ctl_check_profile). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "control/control.h"
#include "core/csv.h"

vc_status vc_ctl_load_kfx(const char *path, int *n, double **y, double **k, vc_error *err)
{
    *n = 0;
    *y = *k = NULL;
    vc_csv *t = NULL;
    vc_status st = vc_csv_read(path, &t, err);
    if (st != VC_OK)
        return st;
    int cx = vc_csv_col(t, "x_m"), ck = vc_csv_col(t, "Kf_N_per_A");
    int ci = vc_csv_col(t, "i_A"), cf = vc_csv_col(t, "F_N");
    if (cx < 0 || (ck < 0 && (ci < 0 || cf < 0)))
        st = vc_error_set(err, VC_ERR_INPUT, path, t->header_line,
                          "a Kf(x) table needs x_m and Kf_N_per_A, or x_m, i_A and F_N");
    if (st == VC_OK)
        st = vc_csv_check_rows(t, 2, err);
    if (st == VC_OK)
        st = vc_csv_check_increasing(t, cx, err);
    if (st == VC_OK) {
        *y = malloc((size_t)t->n_rows * sizeof(double));
        *k = malloc((size_t)t->n_rows * sizeof(double));
        if (!*y || !*k)
            st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    }
    for (int j = 0; st == VC_OK && j < t->n_rows; j++) {
        (*y)[j] = vc_csv_at(t, j, cx);
        (*k)[j] = ck >= 0 ? vc_csv_at(t, j, ck) : vc_csv_at(t, j, cf) / vc_csv_at(t, j, ci);
        if (!((*k)[j] > 0) || !isfinite((*k)[j]))
            st = vc_error_set(err, VC_ERR_INPUT, path, t->line[j],
                              "Kf %g N/A is not positive (a row with zero current?)", (*k)[j]);
    }
    if (st == VC_OK)
        *n = t->n_rows;
    else {
        free(*y);
        free(*k);
        *y = *k = NULL;
    }
    vc_csv_free(&t);
    return st;
}

vc_status vc_ctl_design_kfx(const vc_design *d, char *from, size_t size, int *n, double **y,
                            double **k, vc_error *err)
{
    *n = 0;
    *y = *k = NULL;
    from[0] = '\0';
    if (!d->plant.kfx[0])
        return VC_OK;
    int w = snprintf(from, size, "%s", d->files.kfx); /* resolved at load (core/design.h) */
    if (w < 0 || (size_t)w >= size)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "plant.kfx: path too long");
    vc_status st = vc_ctl_load_kfx(from, n, y, k, err);
    if (st != VC_OK)
        vc_error_prefix(err, "plant.kfx: ");
    return st;
}

vc_status vc_ctl_check_profile(const vc_device *dev, const vc_design *d, const vc_ctl_opts *o,
                               int kfx_n, const double *kfx_y_m, const double *kfx_N_per_A,
                               const vc_tran_lxi *lxi, double kf_magnet_factor, int trace,
                               const vc_profile *prof, vc_fw_params *fw,
                               vc_tran_params *plant, vc_tran_limits *lim, vc_tran_result **r,
                               vc_error *err)
{
    vc_status st = vc_ctl_from_device(dev, o, fw, plant, err);
    if (st != VC_OK)
        return st;
    plant->record_trace = trace;
    plant->kfx_n = kfx_n;
    plant->kfx_y_m = kfx_y_m;
    plant->kfx_N_per_A = kfx_N_per_A;
    if (lxi)
        plant->lxi = *lxi;
    plant->kf_magnet_factor = kf_magnet_factor;
    if ((st = vc_tran_run(plant, fw, prof, r, err)) != VC_OK)
        return st;
    vc_ctl_limits_from_design(d, lim);
    vc_tran_check(*r, lim);
    return VC_OK;
}

vc_status vc_ctl_magnet_kf_factor(const vc_device *dev, double coil_rise_K, double *factor,
                                  double *T_m_K, vc_error *err)
{
    const vc_design *d = vc_device_design(dev);
    *factor = 1.0;
    *T_m_K = d->magnet.temperature_K;
    const vc_device_value *kf = &vc_device_plant_of(dev)->kf_N_per_A;
    if (!(d->thermal.magnet_coupling > 0) || kf->source != VC_DEVICE_FEM || d->plant.kfx[0])
        return VC_OK;
    vc_design hot = *d;
    hot.magnet.temperature_K = vc_design_magnet_temperature(d, coil_rise_K);
    vc_device_opts o;
    vc_device_opts_default(&o);
    vc_device *h = NULL;
    vc_status st = vc_device_new(&hot, &o, &h, err);
    if (st == VC_OK) {
        *factor = vc_device_model(h)->kf_N_per_A.value / vc_device_model(dev)->kf_N_per_A.value;
        *T_m_K = hot.magnet.temperature_K;
    } else {
        vc_error_prefix(err, "the magnets at %.4g degC (thermal.magnet_coupling): ",
                        hot.magnet.temperature_K - 273.15);
    }
    vc_device_free(&h);
    return st;
}
