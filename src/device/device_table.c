/* device_table.c - the plant's tables from the FEM (device.h, "Plant tables"): the
 * incremental inductance L_inc(x, i) = dpsi/di over a grid of positions and currents,
 * each point one solve of the device's FEM handle (the kind's solve: the flat kind's
 * dpsi/di with the end turns, the round kind's axisymmetric one; docs/fem.md,
 * "Incremental inductance, both kinds"). Positions are as the plant gives them (the
 * coil's displacement along +y, the handle's x), so a caller that shifts the plant's
 * positions shifts this table's with them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "device/device_int.h"

void vc_device_lxi_free(vc_device_lxi *t)
{
    if (!t)
        return;
    free(t->y_m);
    free(t->i_A);
    free(t->L_H);
    memset(t, 0, sizeof *t);
}

static vc_status lxi_check(const vc_device *dev, const double *y, int ny, const double *i,
                           int ni, vc_error *err)
{
    if (!dev->o.fem)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "plant L(x, i) table: the device was built without the FEM (the "
                            "analytic model has no L(x, i))");
    if (ny < 1 || ni < 1 || ny > VC_DEVICE_LXI_MAX || ni > VC_DEVICE_LXI_MAX)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                            "plant L(x, i) table of %d positions and %d currents (1..%d each)",
                            ny, ni, VC_DEVICE_LXI_MAX);
    for (int j = 0; j < ny; j++)
        if (!isfinite(y[j]) || (j > 0 && !(y[j] > y[j - 1])))
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                                "plant L(x, i) table: position %d (%g m) does not increase", j + 1,
                                y[j]);
    for (int m = 0; m < ni; m++)
        if (!isfinite(i[m]) || (m > 0 && !(i[m] > i[m - 1])))
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                                "plant L(x, i) table: current %d (%g A) does not increase", m + 1,
                                i[m]);
    return VC_OK;
}

vc_status vc_device_l_table(vc_device *dev, const double *y_m, int ny, const double *i_A, int ni,
                            vc_device_lxi *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_status st = lxi_check(dev, y_m, ny, i_A, ni, err);
    if (st != VC_OK)
        return st;
    out->y_m = malloc((size_t)ny * sizeof *out->y_m);
    out->i_A = malloc((size_t)ni * sizeof *out->i_A);
    out->L_H = malloc((size_t)ny * (size_t)ni * sizeof *out->L_H);
    if (!out->y_m || !out->i_A || !out->L_H) {
        vc_device_lxi_free(out);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (plant L(x, i) table)");
    }
    memcpy(out->y_m, y_m, (size_t)ny * sizeof *y_m);
    memcpy(out->i_A, i_A, (size_t)ni * sizeof *i_A);
    out->ny = ny;
    out->ni = ni;
    for (int j = 0; j < ny; j++)
        for (int m = 0; m < ni; m++) {
            vc_device_point p;
            if ((st = vc_device_solve(dev, y_m[j], 0, i_A[m], &p, err)) != VC_OK) {
                vc_device_lxi_free(out);
                return st;
            }
            if (!(isfinite(p.l_H) && p.l_H > 0)) {
                vc_device_lxi_free(out);
                return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                                    "plant L(x, i) table: the FEM's incremental L at %g mm, %g A "
                                    "is %g H",
                                    y_m[j] * 1e3, i_A[m], p.l_H);
            }
            out->L_H[j * ni + m] = p.l_H;
        }
    out->source = VC_DEVICE_FEM;
    snprintf(out->note, sizeof out->note,
             "the %s FEM's incremental L dpsi/di at %d positions (%.4g .. %.4g mm) x %d currents "
             "(%.4g .. %.4g A)%s",
             dev->ops->name, ny, y_m[0] * 1e3, y_m[ny - 1] * 1e3, ni, i_A[0], i_A[ni - 1],
             strcmp(dev->ops->name, "flat") == 0 ? ", with the end turns" : "");
    return VC_OK;
}
