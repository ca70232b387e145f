/* control_lxi.c - the plant's L_inc(x, i) and Kf(x, i) tables planned for a set of
 * profiles: their travel, the drive's current range, the device's tables over both
 * (control.h, docs/transient.md). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "control/control.h"

void vc_ctl_profiles_travel(const vc_profile *const *prof, int n, double *y_lo_m, double *y_hi_m)
{
    /* the plant's positions are y = -x (transient.h, the Kf(x) table's) */
    double lo, hi;
    vc_profile_travel(prof, n, &lo, &hi);
    *y_lo_m = -hi + 0.0; /* -0 (the rest sample negated) reads 0 */
    *y_hi_m = -lo + 0.0;
}

vc_status vc_ctl_lxi_for_profiles(vc_device *dev, const vc_profile *const *prof, int n,
                                  vc_device_lxi *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    const vc_device_plant *pl = vc_device_plant_of(dev);
    const vc_device_value *l = &pl->l_H;
    const vc_design *d = vc_device_design(dev);
    /* the FEM's Kf(x, i) outranks its own Kf(x); a given plant.kf or a measured plant.kfx
     * table outranks both */
    int kf_fem = pl->kf_N_per_A.source == VC_DEVICE_FEM && !d->plant.kfx[0];
    int what = (l->source == VC_DEVICE_FEM ? VC_DEVICE_LXI_L : 0) | (kf_fem ? VC_DEVICE_LXI_KF : 0);
    vc_status st = VC_OK;
    if (what) {
        double y_lo, y_hi;
        vc_ctl_profiles_travel(prof, n, &y_lo, &y_hi);
        vc_tran_limits lim;
        vc_ctl_limits_from_design(d, &lim);
        double i_max = d->drive.current_max_A > 0 ? d->drive.current_max_A : lim.current_peak_A;
        st = vc_device_l_table_plant(dev, y_lo, y_hi, isfinite(i_max) ? i_max : 0.0, what, out,
                                     err);
    }
    if (st == VC_OK && !(what & VC_DEVICE_LXI_L))
        snprintf(out->note, sizeof out->note, "the plant's L is %s's, not the FEM's: the constant L",
                 l->source == VC_DEVICE_ANALYTIC ? "the analytic model" : "plant.l");
    if (st == VC_OK && !kf_fem)
        snprintf(out->kf_note, sizeof out->kf_note, "the plant's Kf is %s: %s",
                 d->plant.kfx[0] ? "plant.kfx's, a measured table" : "not the FEM's",
                 d->plant.kfx[0] ? "that Kf(x)" : "the constant Kf");
    return st;
}

void vc_ctl_lxi_tran(const vc_device_lxi *t, vc_tran_lxi *out)
{
    memset(out, 0, sizeof *out);
    if (!t || t->ny < 1)
        return;
    *out = (vc_tran_lxi){t->ny, t->ni, t->y_m, t->i_A, t->L_H, t->kf_N_per_A};
}
