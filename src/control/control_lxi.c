/* control_lxi.c - the plant's L_inc(x, i) table planned for a set of profiles: their
 * travel, the drive's current range, the device's table over both (control.h,
 * docs/transient.md). */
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
    const vc_device_value *l = &vc_device_plant_of(dev)->l_H;
    if (l->source != VC_DEVICE_FEM) {
        snprintf(out->note, sizeof out->note, "the plant's L is %s's, not the FEM's: the constant L",
                 l->source == VC_DEVICE_ANALYTIC ? "the analytic model" : "plant.l");
        return VC_OK;
    }
    double y_lo, y_hi;
    vc_ctl_profiles_travel(prof, n, &y_lo, &y_hi);
    const vc_design *d = vc_device_design(dev);
    vc_tran_limits lim;
    vc_ctl_limits_from_design(d, &lim);
    double i_max = d->drive.current_max_A > 0 ? d->drive.current_max_A : lim.current_peak_A;
    return vc_device_l_table_plant(dev, y_lo, y_hi, isfinite(i_max) ? i_max : 0.0, out, err);
}
