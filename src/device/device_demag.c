/* device_demag.c - the magnets against irreversible demagnetisation (docs/fem.md,
 * "Magnets"): the worst reverse field of a coupled solve at each profile's peak
 * current, both signs, with the coil at rest, against the knee HcJ at the hottest
 * magnet temperature (Furlani, "Permanent Magnet and Electromechanical Devices",
 * 2001, 2.4: a sintered NdFeB magnet recovers along its recoil line as long as the
 * field along its magnetisation stays above -HcJ; HcJ falls by about 0.6 %/K). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "device/device.h"

/* The worst reverse fields of the device's coupled solve at (x, i): away from the corners
 * (H, xy) and the element peak (He), and the plant's Kf there. */
static vc_status solve_at(vc_device *dev, double x, double i, double *H, double xy[2],
                          double *He, double *kf, vc_error *err)
{
    vc_device_coupled c;
    vc_status st = vc_device_solve_coupled(dev, x, i, &c, err);
    if (st != VC_OK)
        return st;
    *H = c.magnets.H_far_reverse_A_per_m;
    memcpy(xy, c.magnets.xy_m, 2 * sizeof *xy);
    *He = c.magnets.H_reverse_A_per_m;
    *kf = c.kf_N_per_A;
    return VC_OK;
}

vc_status vc_device_demag_check(const vc_design *d, int n, const double *i_peak_A,
                             const char *const *names, vc_device_demag *r, vc_error *err)
{
    const double rest = 0.0;
    return vc_device_demag_check_stroke(d, n, i_peak_A, names, 1, &rest, r, err);
}

/* One profile's row: the worst reverse field over the positions and both signs. */
static vc_status demag_row(vc_device *dev, const char *name, int n_pos, const double *pos_m,
                           vc_device_demag_row *row, vc_error *err)
{
    double x_kf = INFINITY;
    for (int q = 0; q < n_pos; q++)
        for (int s = -1; s <= 1; s += 2) {
            double H = NAN, xy[2] = {0.0, 0.0}, He = NAN, kf = NAN;
            vc_status st = solve_at(dev, pos_m[q], s * row->i_A, &H, xy, &He, &kf, err);
            if (st != VC_OK) {
                vc_error_prefix(err, "demagnetisation check, %s at %+.4g A, coil at %+.4g mm: ",
                                name, s * row->i_A, pos_m[q] * 1e3);
                return st;
            }
            if (s > 0 && fabs(pos_m[q]) < fabs(x_kf)) { /* Kf nearest rest, at the peak */
                x_kf = pos_m[q];
                row->kf_N_per_A = kf;
            }
            row->H_element_A_per_m = fmax(row->H_element_A_per_m, He);
            if (H > row->H_reverse_A_per_m) {
                row->H_reverse_A_per_m = H;
                row->xy_m[0] = xy[0];
                row->xy_m[1] = xy[1];
                row->x_m = pos_m[q];
            }
        }
    return VC_OK;
}

vc_status vc_device_demag_check_stroke(const vc_design *d, int n, const double *i_peak_A,
                                    const char *const *names, int n_pos, const double *pos_m,
                                    vc_device_demag *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    if (n_pos < 1 || n_pos > VC_DEVICE_DEMAG_POS_MAX)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                            "demagnetisation check over %d coil positions (1..%d)", n_pos,
                            VC_DEVICE_DEMAG_POS_MAX);
    r->n_pos = n_pos;
    r->pos_lo_m = r->pos_hi_m = pos_m[0];
    for (int q = 0; q < n_pos; q++) {
        if (!isfinite(pos_m[q]))
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                                "demagnetisation check: coil position %d is not finite", q + 1);
        r->pos_lo_m = fmin(r->pos_lo_m, pos_m[q]);
        r->pos_hi_m = fmax(r->pos_hi_m, pos_m[q]);
    }
    r->pass = 1;
    r->magnet_T_K = r->magnet_T_given_K = d->magnet.temperature_K;
    r->hcj_A_per_m = vc_design_magnet_hcj(d);
    r->br_T = vc_design_magnet_br(d);
    if (!(d->magnet.hcj_A_per_m > 0.0)) {
        r->skipped = 1;
        snprintf(r->reason, sizeof r->reason,
                 "magnet.hcj is none (give magnet.grade or magnet.hcj for the check)");
        return VC_OK;
    }
    r->n = n < VC_DEVICE_DEMAG_MAX ? n : VC_DEVICE_DEMAG_MAX;
    /* the kind's coupled solve (device.h); the device needs no FEM of its own */
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.fem = 0;
    vc_device *dev = NULL;
    vc_status st = vc_device_new(d, &dop, &dev, err);
    for (int k = 0; k < r->n && st == VC_OK; k++) {
        r->row[k].H_reverse_A_per_m = r->row[k].H_element_A_per_m = -INFINITY;
        snprintf(r->row[k].name, sizeof r->row[k].name, "%s", names[k]);
        r->row[k].i_A = fabs(i_peak_A[k]);
        if ((st = demag_row(dev, names[k], n_pos, pos_m, &r->row[k], err)) != VC_OK)
            break;
        r->row[k].margin = 1.0 - r->row[k].H_reverse_A_per_m / r->hcj_A_per_m;
        if (r->row[k].margin < r->row[r->worst].margin)
            r->worst = k;
        if (!(r->row[k].margin >= 0.0))
            r->pass = 0;
    }
    vc_device_free(&dev);
    return st;
}
