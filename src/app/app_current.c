/* app_current.c - `vcoil fem --current-sweep` on a flat design: F(i), Kf(i) = F/i and
 * the incremental Le(i) at one position, the half model solving the magnets and the
 * coil together (docs/fem.md, "Large-signal parameters"). The round kind's is
 * vc_app_round_current (app_round.c); both fill the same result, which one writer
 * puts into the CSV (vc_app_current_csv). */
#include <math.h>
#include <string.h>

#include "app/app.h"
#include "core/csv.h"

static vc_status solve_at(const vc_design *d, const vc_app_fem_opts *o, double i,
                          vc_app_fem_result *fr, vc_error *err)
{
    vc_app_fem_opts q = *o;
    q.symmetry = (int)VC_SYM_HALF;
    q.current_design = 0;
    q.current_A = i;
    q.vtk = q.plot = NULL;
    q.log = NULL;
    vc_status st = vc_app_fem(d, &q, fr, err);
    if (st != VC_OK)
        vc_error_prefix(err, "at %.4g A: ", i);
    return st;
}

vc_status vc_app_flat_current(const vc_design *d, const vc_app_fem_opts *o, double i_from_A,
                              double i_to_A, int steps, const char *csv,
                              vc_app_round_current_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    r->flat = 1;
    if (steps < 2 || steps > VC_APP_STROKE_MAX || !(i_to_A > i_from_A))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "current sweep: 2..%d steps from < to",
                            VC_APP_STROKE_MAX);
    r->position_m = o->position_m;
    vc_app_fem_result fr;
    vc_status st = solve_at(d, o, 0.0, &fr, err);
    if (st != VC_OK)
        return st;
    r->Bl0_N_per_A = fr.out.Kf_N_per_A; /* magnets only: 2 N l <Bx> */
    for (int k = 0; k < steps; k++) {
        double i = i_from_A + (i_to_A - i_from_A) * k / (steps - 1);
        if ((st = solve_at(d, o, i, &fr, err)) != VC_OK)
            return st;
        r->i_A[k] = i;
        r->F_N[k] = fr.out.force_N;
        r->F_stress_N[k] = fr.out.force_stress_N;
        r->Bl_eff_N_per_A[k] = i != 0.0 ? fr.out.force_N / i : (double)NAN;
        r->Le_H[k] = fr.out.L_incremental_H;
        r->n = k + 1;
    }
    return csv ? vc_app_current_csv(csv, r, err) : VC_OK;
}

vc_status vc_app_current_csv(const char *path, const vc_app_round_current_result *r, vc_error *err)
{
    enum { NC = 5 };
    double rows[VC_APP_STROKE_MAX * NC];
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
