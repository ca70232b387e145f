/* control_size.c - the sizing's current row with the loop's response (size.h,
 * vc_size_loop_fn; docs/sizing.md "The loop's current"): the transient check's loop,
 * as `vcoil run` runs it, on a design the sizing is about to write. */
#include "control/control.h"

#include <stdlib.h>
#include <string.h>

#include "device/device.h"
#include "size/size.h"

/* One profile's closed-loop peak current on dev with the Kf(x) table y, k (n points, y
 * along +y): the plant's and, as `vcoil run` gives it, the controller's compensation. */
static vc_status peak_on(const vc_device *dev, const vc_design *d, int n, const double *y, const double *k,
                         const vc_profile *prof, double *i_peak_A, vc_error *err)
{
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    if (d->control.kf_N_per_A == 0) {
        co.kfx_n = n;
        co.kfx_y_m = y;
        co.kfx_N_per_A = k;
    }
    vc_fw_params fw;
    vc_tran_params pl;
    vc_tran_limits lim;
    vc_tran_result *r = NULL;
    vc_status st = vc_ctl_check_profile(dev, d, &co, n, y, k, NULL, 1.0, 0, prof, &fw, &pl, &lim, &r, err);
    if (st == VC_OK)
        *i_peak_A = r->i_peak_A;
    vc_tran_result_free(&r);
    return st;
}

vc_status vc_ctl_size_loop(const vc_design *d, const double *x_m, const double *kf_rel, int nk,
                           const vc_profile *const *prof, int n, double *i_peak_A, void *user, vc_error *err)
{
    (void)user;
    if (nk > VC_SIZE_FEM_MAX_STROKE)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "the loop's current: %d Kf(x) points (at most %d)",
                            nk, (int)VC_SIZE_FEM_MAX_STROKE);
    vc_device_opts dop; /* the FEM's Kf at rest and L, as run's device has them */
    vc_device_opts_default(&dop);
    vc_device *dev = NULL;
    vc_status st = vc_device_new(d, &dop, &dev, err);
    double y[VC_SIZE_FEM_MAX_STROKE], k[VC_SIZE_FEM_MAX_STROKE];
    int ny = 0;
    double *ly = NULL, *lk = NULL;
    char from[VC_PATH_MAX + 32];
    if (st == VC_OK && d->plant.kfx[0]) /* a measured table: the plant's own, as run takes it */
        st = vc_ctl_design_kfx(d, from, sizeof from, &ny, &ly, &lk, err);
    else if (st == VC_OK && d->plant.kf_N_per_A == 0) { /* y = -x, increasing (transient.h) */
        double kf0 = vc_device_plant_of(dev)->kf_N_per_A.value;
        for (int j = 0; j < nk; j++) {
            y[j] = -x_m[nk - 1 - j] + 0.0; /* + 0.0: -0 reads 0 */
            k[j] = kf0 * kf_rel[nk - 1 - j];
        }
        ny = nk;
    }
    for (int q = 0; q < n && st == VC_OK; q++)
        st = peak_on(dev, d, ny, ly ? ly : y, lk ? lk : k, prof[q], &i_peak_A[q], err);
    free(ly);
    free(lk);
    vc_device_free(&dev);
    if (st != VC_OK)
        vc_error_prefix(err, "the loop's current (the transient on the sized design): ");
    return st;
}
