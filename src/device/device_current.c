/* device_current.c - `vcoil fem --current-sweep`: F(i), Kf(i) = F/i and the incremental
 * Le(i) at one position, the coil's current solved with the magnets (the device's
 * coupled solve: the flat half model, the round axisymmetric solve; docs/fem.md,
 * "Large-signal parameters"), for every kind; one writer puts it into the CSV
 * (vc_device_current_csv). */
#include <math.h>
#include <string.h>

#include "device/device.h"
#include "core/csv.h"

vc_status vc_device_current_sweep(const vc_design *d, double position_m, double i_from_A,
                                  double i_to_A, int steps, const char *csv,
                                  vc_device_current_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    if (steps < 2 || steps > VC_DEVICE_CURRENT_MAX || !(i_to_A > i_from_A))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "current sweep: 2..%d steps from < to",
                            VC_DEVICE_CURRENT_MAX);
    vc_error ek; /* the rendering's words: the planar FEM's half model, else round */
    r->flat = vc_device_supports(d->actuator.kind, "planar FEM", &ek) == VC_OK;
    r->position_m = position_m;
    r->Bl0_N_per_A = NAN;
    vc_device_opts dop; /* the coupled solves need no FEM at rest */
    vc_device_opts_default(&dop);
    dop.fem = 0;
    vc_device *dev = NULL;
    vc_status st = vc_device_new(d, &dop, &dev, err);
    for (int k = 0; k <= steps && st == VC_OK; k++) {
        /* the steps, then the magnets alone at 0 A when no point gave their Kf */
        if (k == steps && isfinite(r->Bl0_N_per_A))
            break;
        double i = k < steps ? i_from_A + (i_to_A - i_from_A) * k / (steps - 1) : 0.0;
        vc_device_coupled c;
        if ((st = vc_device_solve_coupled(dev, position_m, i, &c, err)) != VC_OK) {
            vc_error_prefix(err, "at %.4g A: ", i);
            break;
        }
        if (isfinite(c.kf_magnets_N_per_A))
            r->Bl0_N_per_A = c.kf_magnets_N_per_A;
        if (k == steps)
            break;
        r->i_A[k] = i;
        r->F_N[k] = c.force_N;
        r->F_stress_N[k] = c.force_stress_N;
        r->Bl_eff_N_per_A[k] = i != 0.0 ? c.force_N / i : (double)NAN;
        r->Le_H[k] = c.l_incremental_H;
        r->n = k + 1;
    }
    vc_device_free(&dev);
    if (st != VC_OK)
        return st;
    return csv ? vc_device_current_csv(csv, r, err) : VC_OK;
}

vc_status vc_device_current_csv(const char *path, const vc_device_current_result *r, vc_error *err)
{
    enum { NC = 5 };
    double rows[VC_DEVICE_CURRENT_MAX * NC];
    for (int k = 0; k < r->n; k++) {
        double v[NC] = {r->i_A[k], r->F_N[k], r->F_stress_N[k], r->Bl_eff_N_per_A[k], r->Le_H[k]};
        memcpy(&rows[k * NC], v, sizeof v);
    }
    /* the kinds' words for F / i (the rendering differs, the table does not) */
    const char *names[NC] = {"i_A", "F_N", "F_stress_N",
                             r->flat ? "Kf_eff_N_per_A" : "Bl_eff_N_per_A", "Le_H"};
    return vc_csv_write(path,
                        r->flat ? "vcoil fem --current-sweep (flat, half model): F(i) at one position"
                                : "vcoil fem --current-sweep (round): F(i) at one position",
                        names, NC, rows, r->n, err);
}
