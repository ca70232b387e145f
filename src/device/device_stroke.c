/* device_stroke.c - the flat kind's FEM request (vc_device_fem_request: the analytic
 * model at the design, the geometry through the device's mapping, the current, the
 * quarter model's limits) and Kf over the stroke (paper Fig. 16; vc_device_stroke: one
 * sliding mesh, or every position meshed cold), with Le(x), the reluctance force and
 * Klippel's limits, and its table and figure (docs/fem.md, "Stroke sweeps"); the round
 * kind's Bl(x), Le(x) over the stroke (vc_device_round_stroke, docs/round.md). The text
 * and JSON are the app's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "device/device.h"
#include "core/csv.h"
#include "plot/plot.h"

/* The solver's inputs for a design: the analytic model (turns, design current, the
 * analytic field to compare with), the geometry and the fem keys. iron holds the
 * B-H file's path that in points to. */
vc_status vc_device_fem_request(const vc_design *d, const vc_device_fem_req *o, vc_actuator_params *p,
                                vc_actuator *a, vc_fem_actuator_in *in, char *iron, size_t iron_size,
                                vc_error *err)
{
    double hb, lb;
    vc_actuator_params_from_design(d, p, &hb, &lb);
    vc_status st = vc_actuator_eval(p, hb, lb, a, NULL, NULL, err);
    vc_device_fem_inputs(d, a, in, iron, iron_size);
    /* the position from rest; the device adds coil.rest_offset and refuses an explicit
     * quarter model off the field's centre */
    if (st == VC_OK)
        st = vc_device_mesh_geom(d, o->position_m, o->symmetry, &in->geom, err);
    if (st == VC_OK && o->log && o->symmetry < 0 && d->fem.symmetry == (int)VC_SYM_QUARTER &&
        in->geom.symmetry != VC_SYM_QUARTER) {
        char msg[240];
        snprintf(msg, sizeof msg, "fem: the coil is %+.4g mm from the field's centre (coil.rest_offset "
                 "and --position): the half model, not the design's quarter", in->geom.position * 1e3);
        o->log(0, msg, o->log_user);
    }
    in->current_A = o->current_design ? a->i_design_A : o->current_A;
    /* the quarter model solves the magnets nonlinearly and adds the coil with the
     * permeability frozen (docs/architecture.md): valid near the drive's current,
     * not far above it, where the half model solves magnets and coil together */
    double i_drive = d->drive.current_max_A;
    if (st == VC_OK && in->geom.symmetry == VC_SYM_QUARTER && i_drive > 0 &&
        fabs(in->current_A) > i_drive) {
        char msg[300];
        if (o->symmetry < 0) {
            st = vc_device_mesh_geom(d, o->position_m, (int)VC_SYM_HALF, &in->geom, err);
            snprintf(msg, sizeof msg, "fem: %.4g A is above the drive's %.4g A (drive.current_max): "
                     "the half model, solved with the coil current (not the quarter model's "
                     "frozen permeability)", in->current_A, i_drive);
        } else {
            snprintf(msg, sizeof msg, "the quarter model freezes the iron's permeability at the "
                     "magnets' field: at %.4g A (%.3g x drive.current_max) its force is not "
                     "trustworthy; --symmetry half solves the coil current nonlinearly",
                     in->current_A, fabs(in->current_A) / i_drive);
        }
        if (o->log)
            o->log(o->symmetry < 0 ? 0 : 1, msg, o->log_user);
    }
    return st;
}

/* One solve for a design, the actuator freed again (sweeps and strokes keep only the
 * figures). in is filled as vc_device_fem_request does, without the B-H path. */
static vc_status fem_solve_once(const vc_design *d, const vc_device_fem_req *o, vc_fem_actuator_in *in,
                                vc_fem_actuator_out *out, vc_error *err)
{
    vc_actuator_params p;
    vc_actuator a;
    char iron[600];
    memset(out, 0, sizeof *out);
    vc_fem_actuator *act = NULL;
    vc_status st = vc_device_fem_request(d, o, &p, &a, in, iron, sizeof iron, err);
    if (st == VC_OK)
        st = vc_fem_actuator_solve(in, out, &act, NULL, NULL, err);
    vc_fem_actuator_free(&act);
    in->iron_path = NULL;
    return st;
}

/* Where Kf(x)/Kf_max crosses `frac`, by linear interpolation between samples, walking
 * out from the maximum towards index `to` (-1: 0, +1: n-1); NAN when it never does. */
static double stroke_limit(const double *x, const double *kf, int n, int imax, int dir, double frac)
{
    double target = frac * kf[imax];
    for (int i = imax; i + dir >= 0 && i + dir < n; i += dir) {
        int j = i + dir;
        if (kf[j] <= target)
            return x[i] + (x[j] - x[i]) * (kf[i] - target) / (kf[i] - kf[j]);
    }
    return NAN;
}

/* Le(x), the reluctance force and Klippel's limits from the stroke's samples. */
static void stroke_large_signal(vc_device_stroke_result *r)
{
    r->i0 = 0;
    for (int i = 1; i < r->n; i++)
        if (fabs(r->x_m[i]) < fabs(r->x_m[r->i0]))
            r->i0 = i;
    vc_fem_reluctance_force(r->x_m, r->Le_H, r->i_A, r->n, r->F_rel_N);
    vc_fem_klippel_limits(r->x_m, r->Kf_N_per_A, r->Le_H, r->n, r->i0, &r->klippel);
}

static vc_status stroke_plot(const char *path, const vc_device_stroke_result *r, vc_error *err)
{
    int n = r->n;
    double xm[VC_DEVICE_STROKE_MAX], lim[VC_DEVICE_STROKE_MAX];
    for (int i = 0; i < n; i++) {
        xm[i] = r->x_m[i] * 1e3;
        lim[i] = 0.82 * r->Kf_N_per_A[r->imax];
    }
    double le[VC_DEVICE_STROKE_MAX], ls[VC_DEVICE_STROKE_MAX];
    for (int i = 0; i < n; i++) {
        le[i] = r->Le_H[i] * 1e3;
        ls[i] = r->L_secant_H[i] * 1e3;
    }
    vc_series sk[3] = {{"Kf planar", xm, r->Kf_N_per_A, n, VC_LINE_SOLID, 3},
                       {"Kf, key ends", xm, r->Kf_end_N_per_A, n, VC_LINE_SOLID, 9},
                       {"82 % of max", xm, lim, n, VC_LINE_DASHED, 7}};
    vc_series sl[2] = {{"dpsi/di", xm, le, n, VC_LINE_SOLID, 4},
                       {"secant", xm, ls, n, VC_LINE_DASHED, 2}};
    vc_panel pn[2] = {{"Kf (N/A)", sk, 3, 0}, {"Le, active length (mH)", sl, 2, 0}};
    vc_figure f = {"Kf(x) and Le(x) over the stroke (FEM; paper Fig. 16)", "coil position x (mm)",
                   900, 800, 0};
    return vc_plot_panels(path, &f, pn, 2, err);
}

static vc_status stroke_csv(const char *path, const vc_device_stroke_result *r, vc_error *err)
{
    enum { NC = 10 };
    double rows[VC_DEVICE_STROKE_MAX * NC];
    for (int i = 0; i < r->n; i++) {
        double v[NC] = {r->x_m[i],        r->i_A[i], r->F_N[i],        r->F_stress_N[i],
                        r->Kf_N_per_A[i], r->Le_H[i], r->L_secant_H[i], r->F_rel_N[i],
                        r->Kf_end_N_per_A[i], r->x_centre_m[i]};
        memcpy(&rows[i * NC], v, sizeof v);
    }
    const char *names[NC] = {"x_m", "i_A", "F_N", "F_stress_N", "Kf_N_per_A", "Le_H", "L_secant_H",
                             "F_reluctance_N", "Kf_end_N_per_A", "x_centre_m"};
    return vc_csv_write(path, "vcoil fem --stroke: FEM force over the stroke (fit with vcoil fit kfx); "
                        "x_m from rest, x_centre_m from the field's centre",
                        names, NC, rows, r->n, err);
}

static void stroke_point(vc_device_stroke_result *r, int i, double x, const vc_fem_actuator_in *in,
                         const vc_fem_actuator_out *out)
{
    r->symmetry = vc_symmetry_str(in->geom.symmetry);
    r->turns = in->turns;
    r->x_m[i] = x;
    r->x_centre_m[i] = x + r->rest_offset_m;
    r->i_A[i] = in->current_A;
    r->F_N[i] = out->force_N;
    r->F_stress_N[i] = out->force_stress_N;
    /* at zero current the force is the cogging force and Kf is undefined */
    r->Kf_N_per_A[i] = in->current_A != 0 ? out->force_N / in->current_A : (double)NAN;
    r->Le_H[i] = out->L_incremental_H; /* dpsi/di at the position's operating point */
    r->L_secant_H[i] = out->L_H;
    r->Kf_end_N_per_A[i] = r->Kf_N_per_A[i] * out->Kf_end_factor;
    r->n = i + 1;
}

static double stroke_x(const vc_device_stroke_opts *o, int i)
{
    return o->x_from_m + (o->x_to_m - o->x_from_m) * i / (o->steps - 1);
}

/* The previous method: every position meshed and solved on its own, every figure. */
static vc_status stroke_remesh(const vc_design *d, vc_device_fem_req *o2, const vc_device_stroke_opts *o,
                               vc_device_stroke_result *r, vc_error *err)
{
    for (int i = 0; i < o->steps; i++) {
        o2->position_m = stroke_x(o, i);
        vc_fem_actuator_in in;
        vc_fem_actuator_out out;
        vc_status st = fem_solve_once(d, o2, &in, &out, err);
        if (st != VC_OK) {
            vc_error_prefix(err, "coil at %.4g mm: ", o2->position_m * 1e3);
            return st;
        }
        stroke_point(r, i, o2->position_m, &in, &out);
    }
    return VC_OK;
}

/* One sliding mesh for every position (fem/fem.h vc_fem_stroke_solve), only the forces. */
static vc_status stroke_slide(const vc_design *d, vc_device_fem_req *o2, const vc_device_stroke_opts *o,
                              vc_device_stroke_result *r, vc_error *err)
{
    vc_actuator_params p;
    vc_actuator a;
    vc_fem_actuator_in in;
    char iron[600];
    int n = o->steps;
    double x[VC_DEVICE_STROKE_MAX];
    for (int i = 0; i < n; i++)
        x[i] = stroke_x(o, i);
    /* both ends checked as a position, then the inputs at rest */
    o2->position_m = x[0];
    vc_status st = vc_device_fem_request(d, o2, &p, &a, &in, iron, sizeof iron, err);
    o2->position_m = x[n - 1];
    if (st == VC_OK)
        st = vc_device_fem_request(d, o2, &p, &a, &in, iron, sizeof iron, err);
    o2->position_m = 0;
    if (st == VC_OK)
        st = vc_device_fem_request(d, o2, &p, &a, &in, iron, sizeof iron, err);
    if (st != VC_OK)
        return st;
    /* the engine takes the positions from the field's centre (fem.h) */
    double xc[VC_DEVICE_STROKE_MAX];
    for (int i = 0; i < n; i++)
        xc[i] = x[i] + r->rest_offset_m;
    /* the stroke prints Kf(x), the incremental Le(x) (the reluctance force, X_L) and the
     * secant L beside it: the iron peaks, the magnets' linkage and reverse field and the
     * centre field are not computed */
    in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_LINKAGE | VC_FEM_SKIP_CENTER | VC_FEM_SKIP_MAGNET;
    vc_fem_stroke_opts so;
    vc_fem_stroke_opts_default(&so);
    so.jobs = vc_fem_jobs_auto(o->jobs);
    vc_fem_stroke_info info;
    vc_fem_actuator_out *out = malloc((size_t)n * sizeof *out);
    if (!out)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    st = vc_fem_stroke_solve(&in, xc, n, &so, out, &info, err);
    for (int i = 0; i < n && st == VC_OK; i++)
        stroke_point(r, i, x[i], &in, &out[i]);
    free(out);
    return st;
}

vc_status vc_device_stroke(const vc_design *d, const vc_device_stroke_opts *o, vc_device_stroke_result *r,
                          vc_error *err)
{
    memset(r, 0, sizeof *r);
    if (o->steps < 2 || o->steps > VC_DEVICE_STROKE_MAX || !(o->x_to_m > o->x_from_m))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "stroke: 2..%d steps from < to",
                            VC_DEVICE_STROKE_MAX);
    vc_device_fem_req o2 = o->fem;
    if (o2.symmetry < 0)
        o2.symmetry = (int)VC_SYM_HALF;
    if (o2.current_A == 0 && !o->zero_current)
        o2.current_design = 1;
    int n = o->steps;
    vc_status st = vc_device_rest_offset(d, &r->rest_offset_m, err);
    if (st != VC_OK)
        return st;
    /* a row of keys has no sliding mesh: the previous method, as --remesh */
    st = o->remesh || d->fem.keys > 1 ? stroke_remesh(d, &o2, o, r, err)
                                                : stroke_slide(d, &o2, o, r, err);
    if (st != VC_OK)
        return st;
    for (int i = 0; i < n; i++)
        if (r->Kf_N_per_A[i] > r->Kf_N_per_A[r->imax])
            r->imax = i;
    stroke_large_signal(r);
    const double *kf = r->Kf_N_per_A;
    r->loss_lo = 1 - kf[0] / kf[r->imax];
    r->loss_hi = 1 - kf[n - 1] / kf[r->imax];
    r->x_limit_lo_m = stroke_limit(r->x_m, kf, n, r->imax, -1, 0.82);
    r->x_limit_hi_m = stroke_limit(r->x_m, kf, n, r->imax, +1, 0.82);
    st = o->csv ? stroke_csv(o->csv, r, err) : VC_OK;
    if (st == VC_OK && o->plot)
        st = stroke_plot(o->plot, r, err);
    return st;
}

/* ---- the round kind's stroke (Klippel, "Assessment of voice-coil peak displacement X_max",
 * J. Audio Eng. Soc. 51 (2003) 307: X_Bl, Bl down to 82 % of its rest value; X_L, Le
 * changed by 10 %) ---- */

static vc_status round_csv(const char *path, const vc_device_round_stroke_result *r, vc_error *err)
{
    enum { NC = 9 };
    double *rows = malloc((size_t)r->n * NC * sizeof *rows);
    if (!rows)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < r->n; i++) {
        double v[NC] = {r->x_m[i],        r->i_A[i], r->F_N[i],    r->F_stress_N[i],
                        r->Bl_N_per_A[i], r->Le_H[i], r->F_rel_N[i], r->Le_i_H[i],
                        r->L_secant_H[i]};
        memcpy(&rows[i * NC], v, sizeof v);
    }
    const char *names[NC] = {"x_m", "i_A", "F_N", "F_stress_N", "Kf_N_per_A", "Le_H",
                             "F_reluctance_N", "Le_i_H", "L_secant_H"};
    vc_status st = vc_csv_write(path,
                                "vcoil fem --stroke (round): Bl(x) = Kf_N_per_A, Le(x), force "
                                "and reluctance force (fit with vcoil fit kfx)",
                                names, NC, rows, r->n, err);
    free(rows);
    return st;
}

vc_status vc_device_round_stroke(const vc_design *d, const vc_device_stroke_opts *o,
                                vc_device_round_stroke_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    if (vc_device_round_geom_check(d, err) != VC_OK)
        return err->status;
    if (o->steps < 3 || o->steps > VC_DEVICE_STROKE_MAX || !(o->x_to_m > o->x_from_m))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "stroke: 3..%d steps from < to",
                            VC_DEVICE_STROKE_MAX);
    int n = o->steps;
    int design_i = (o->fem.current_A == 0.0 && !o->zero_current) || o->fem.current_design;
    if (vc_device_rest_offset(d, &r->rest_offset_m, err) != VC_OK)
        return err->status;
    /* the positions from rest (the plant's), xc from the field's centre (the engine's) */
    double xs[VC_DEVICE_STROKE_MAX], xc[VC_DEVICE_STROKE_MAX];
    for (int i = 0; i < n; i++) {
        xs[i] = o->x_from_m + (o->x_to_m - o->x_from_m) * i / (n - 1);
        xc[i] = xs[i] + r->rest_offset_m;
    }
    /* sliding meshes (fem_axi_stroke.c, docs/fem.md "Stroke sweeps"), chains on o->jobs
     * threads, the same bits for any jobs; --remesh: every position meshed on its own */
    vc_fem_stroke_opts so;
    vc_fem_stroke_opts_default(&so);
    so.jobs = o->jobs;
    so.remesh = o->remesh;
    vc_fem_stroke_info info;
    vc_fem_round_out *outs = malloc((size_t)n * sizeof *outs);
    vc_status st = outs ? vc_fem_round_stroke_solve(d, xc, n, design_i, o->fem.current_A, &so,
                                                    outs, &info, err)
                        : vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n && st == VC_OK; i++) {
        double x = xs[i];
        const vc_fem_round_out out = outs[i];
        r->x_m[i] = x;
        r->i_A[i] = out.current_A;
        r->F_N[i] = out.force_N;
        r->F_stress_N[i] = out.force_stress_N;
        r->Bl_N_per_A[i] = out.Kf_N_per_A;
        r->Le_H[i] = out.L_incremental_0_H;
        r->Le_i_H[i] = out.L_incremental_H;
        r->Bl_i_N_per_A[i] = out.current_A != 0.0 ? out.force_N / out.current_A : (double)NAN;
        r->L_secant_H[i] = out.L_H;
        r->turns = out.turns;
        if (fabs(x) < fabs(r->x_m[r->i0]))
            r->i0 = i;
        r->n = i + 1;
    }
    free(outs);
    if (st != VC_OK)
        return st;
    /* the reluctance force to second order in i: the coenergy's i^2 term is
     * (1/2) Le(x, 0) i^2, so F_even = (1/2) i^2 dLe(x, 0)/dx (the small-signal Le) */
    vc_fem_reluctance_force(r->x_m, r->Le_H, r->i_A, n, r->F_rel_N);
    vc_fem_klippel k;
    vc_fem_klippel_limits(r->x_m, r->Bl_N_per_A, r->Le_H, n, r->i0, &k);
    r->X_Bl_lo_m = k.X_Bl_lo_m;
    r->X_Bl_hi_m = k.X_Bl_hi_m;
    r->X_L_lo_m = k.X_L_lo_m;
    r->X_L_hi_m = k.X_L_hi_m;
    r->x_sym_m = k.x_sym_m;
    return o->csv ? round_csv(o->csv, r, err) : VC_OK;
}
