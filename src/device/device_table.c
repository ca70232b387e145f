/* device_table.c - the plant's tables from the FEM (device.h, "Plant tables"): the
 * incremental inductance L_inc(x, i) = dpsi/di and the force constant Kf(x, i) = F / i over
 * a grid of positions and currents, each point one solve of the device's FEM handle giving
 * both (the kind's solve: the flat kind's dpsi/di with the end turns and Kf along the key,
 * the round kind's axisymmetric ones; docs/fem.md, "Incremental inductance, both kinds",
 * docs/transient.md, "L over position and current"). Positions are as the plant gives them (the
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
    free(t->kf_N_per_A);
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

/* Room for a table of ny x ni with its grid copied; nothing solved yet. */
static vc_status lxi_alloc(const double *y_m, int ny, const double *i_A, int ni,
                           vc_device_lxi *out, vc_error *err)
{
    out->y_m = malloc((size_t)ny * sizeof *out->y_m);
    out->i_A = malloc((size_t)ni * sizeof *out->i_A);
    out->L_H = malloc((size_t)ny * (size_t)ni * sizeof *out->L_H);
    out->kf_N_per_A = malloc((size_t)ny * (size_t)ni * sizeof *out->kf_N_per_A);
    if (!out->y_m || !out->i_A || !out->L_H || !out->kf_N_per_A) {
        vc_device_lxi_free(out);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (plant L(x, i) table)");
    }
    memcpy(out->y_m, y_m, (size_t)ny * sizeof *y_m);
    memcpy(out->i_A, i_A, (size_t)ni * sizeof *i_A);
    out->ny = ny;
    out->ni = ni;
    for (int k = 0; k < ny * ni; k++)
        out->L_H[k] = out->kf_N_per_A[k] = NAN; /* NAN: not solved yet */
    return VC_OK;
}

/* Entry (j, m) by one FEM solve, unless solved already (the planner's probes). */
static vc_status lxi_point(vc_device *dev, vc_device_lxi *t, int j, int m, vc_error *err)
{
    int k = j * t->ni + m;
    if (!isnan(t->L_H[k]))
        return VC_OK;
    vc_device_point p;
    /* the table is along the plant's y = -x (transient.h); the device takes x from rest */
    vc_status st = vc_device_solve(dev, -t->y_m[j] + 0.0, 0, t->i_A[m], &p, err);
    if (st != VC_OK)
        return st;
    if (!(isfinite(p.l_H) && p.l_H > 0))
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                            "plant L(x, i) table: the FEM's incremental L at %g mm, %g A is %g H",
                            t->y_m[j] * 1e3, t->i_A[m], p.l_H);
    if (!(isfinite(p.kf_force_N_per_A) && p.kf_force_N_per_A > 0))
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                            "plant Kf(x, i) table: the FEM's F / i at %g mm, %g A is %g N/A",
                            t->y_m[j] * 1e3, t->i_A[m], p.kf_force_N_per_A);
    t->L_H[k] = p.l_H;
    t->kf_N_per_A[k] = p.kf_force_N_per_A;
    t->solves++;
    return VC_OK;
}

static void lxi_note(const vc_device *dev, vc_device_lxi *t)
{
    snprintf(t->note, sizeof t->note,
             "the %s FEM's incremental L dpsi/di at %d positions (%.4g .. %.4g mm) x %d currents "
             "(%.4g .. %.4g A)%s",
             dev->ops->name, t->ny, t->y_m[0] * 1e3, t->y_m[t->ny - 1] * 1e3, t->ni, t->i_A[0],
             t->i_A[t->ni - 1], dev->ops->l_end_turns ? ", with the end turns" : "");
    snprintf(t->kf_note, sizeof t->kf_note,
             "the %s FEM's Kf = F / i (the magnets' at 0 A)%s at %d positions (%.4g .. %.4g mm) x "
             "%d currents (%.4g .. %.4g A)",
             dev->ops->name, dev->ops->l_end_turns ? " along the key" : "", t->ny,
             t->y_m[0] * 1e3, t->y_m[t->ny - 1] * 1e3, t->ni, t->i_A[0], t->i_A[t->ni - 1]);
}

/* The entries not solved yet (lxi_point keeps those it has), then the source and note;
 * st: the caller's status so far (not VC_OK: the table is freed). */
static vc_status lxi_fill(vc_device *dev, vc_device_lxi *out, vc_status st, vc_error *err)
{
    for (int k = 0; st == VC_OK && k < out->ny * out->ni; k++)
        st = lxi_point(dev, out, k / out->ni, k % out->ni, err);
    if (st != VC_OK) {
        vc_device_lxi_free(out);
        return st;
    }
    out->source = VC_DEVICE_FEM;
    lxi_note(dev, out);
    return VC_OK;
}

vc_status vc_device_l_table(vc_device *dev, const double *y_m, int ny, const double *i_A, int ni,
                            vc_device_lxi *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_status st = lxi_check(dev, y_m, ny, i_A, ni, err);
    if (st == VC_OK)
        st = lxi_alloc(y_m, ny, i_A, ni, out, err);
    return lxi_fill(dev, out, st, err);
}

/* The spread (max / min - 1) of the solved entries of v. */
static double lxi_spread(const vc_device_lxi *t, const double *v)
{
    double lo = INFINITY, hi = 0.0;
    for (int k = 0; k < t->ny * t->ni; k++)
        if (!isnan(v[k])) {
            lo = fmin(lo, v[k]);
            hi = fmax(hi, v[k]);
        }
    return hi / lo - 1.0;
}

/* Kf's largest spread over the currents at one position (max / min - 1 over the solved
 * entries of a row): Kf moves much more with x than with i, so only the rows tell i's part. */
static double kf_current_spread(const vc_device_lxi *t)
{
    double worst = 0.0;
    for (int j = 0; j < t->ny; j++) {
        double lo = INFINITY, hi = 0.0;
        for (int m = 0; m < t->ni; m++) {
            double k = t->kf_N_per_A[j * t->ni + m];
            if (!isnan(k)) {
                lo = fmin(lo, k);
                hi = fmax(hi, k);
            }
        }
        if (hi > 0)
            worst = fmax(worst, hi / lo - 1.0);
    }
    return worst;
}

/* The plant's grid: positions over the travel, currents over the drive's range (one, 0 A,
 * for linear iron). */
static void plant_grid(const vc_device *dev, double y_lo, double y_hi, double i_max, double *y,
                       int *ny, double *i, int *ni)
{
    *ny = y_hi > y_lo ? VC_DEVICE_LXI_PLANT_NY : 1;
    for (int j = 0; j < *ny; j++)
        y[j] = *ny > 1 ? y_lo + (y_hi - y_lo) * j / (*ny - 1) : y_lo;
    /* linear iron (iron.mu_r): the field is linear in i, so dpsi/di does not depend on it */
    int linear = dev->d.iron.mu_r > 0.0;
    *ni = linear || !(i_max > 0) ? 1 : 3;
    i[0] = *ni > 1 ? -i_max : 0.0;
    if (*ni > 1) {
        i[1] = 0.0;
        i[2] = i_max;
    }
}

/* The arrays of t freed, its counts, notes and source kept (a table found flat). */
static void lxi_drop_arrays(vc_device_lxi *t)
{
    free(t->y_m);
    free(t->i_A);
    free(t->L_H);
    free(t->kf_N_per_A);
    t->y_m = t->i_A = t->L_H = t->kf_N_per_A = NULL;
    t->ny = t->ni = 0;
}

/* Why the plant's Kf(x, i) is not built (want: asked for; ks: its spread over the currents). */
static void kf_flat_note(const vc_device *dev, vc_device_lxi *t, int want, int ni, double ks,
                         const double *i)
{
    if (!want)
        t->kf_note[0] = '\0'; /* not asked for: the caller says why */
    else if (ni < 2)
        snprintf(t->kf_note, sizeof t->kf_note,
                 "one current (linear iron or no drive current): Kf(x)");
    else
        snprintf(t->kf_note, sizeof t->kf_note,
                 "flat in i: the %s FEM's Kf = F / i varies by %.3g %% (< %.3g %%) over %.4g .. "
                 "%.4g A at a position (%d solves): Kf(x)",
                 dev->ops->name, 100 * ks, 100 * VC_DEVICE_LXI_FLAT, i[0], i[ni - 1], t->solves);
}

vc_status vc_device_l_table_plant(vc_device *dev, double y_lo_m, double y_hi_m, double i_max_A,
                                  int what, vc_device_lxi *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    if (!(isfinite(y_lo_m) && isfinite(y_hi_m) && y_hi_m >= y_lo_m && isfinite(i_max_A) &&
          i_max_A >= 0))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                            "plant L(x, i) table over %g .. %g mm and +-%g A", y_lo_m * 1e3,
                            y_hi_m * 1e3, i_max_A);
    double y[VC_DEVICE_LXI_PLANT_NY], i[3];
    int ny, ni;
    plant_grid(dev, y_lo_m, y_hi_m, i_max_A, y, &ny, i, &ni);
    vc_status st = lxi_check(dev, y, ny, i, ni, err);
    if (st == VC_OK)
        st = lxi_alloc(y, ny, i, ni, out, err);
    /* the probes: the travel's ends and middle at 0 A, the middle at -+i_max */
    int jm = ny / 2, m0 = ni / 2;
    const int probe[5][2] = {{jm, m0}, {0, m0}, {ny - 1, m0}, {jm, 0}, {jm, ni - 1}};
    for (int q = 0; st == VC_OK && q < 5; q++)
        st = lxi_point(dev, out, probe[q][0], probe[q][1], err);
    if (st != VC_OK)
        return lxi_fill(dev, out, st, err); /* frees it */
    double spread = lxi_spread(out, out->L_H);
    int want_l = (what & VC_DEVICE_LXI_L) != 0, want_kf = (what & VC_DEVICE_LXI_KF) != 0;
    int keep_l = want_l && !(spread < VC_DEVICE_LXI_FLAT);
    /* Kf's current dependence where L does not tell it: the travel's ends at -+i_max too (at
     * the field's centre the reluctance force's dL/dx is 0, and the quarter model's F / i
     * does not move with i at all) */
    for (int q = 0; st == VC_OK && !keep_l && want_kf && ni > 1 && q < 4; q++)
        st = lxi_point(dev, out, q < 2 ? 0 : ny - 1, q % 2 ? ni - 1 : 0, err);
    if (st != VC_OK)
        return lxi_fill(dev, out, st, err);
    double ks = kf_current_spread(out);
    out->source = VC_DEVICE_FEM;
    if (!keep_l && !(want_kf && ni > 1 && !(ks < VC_DEVICE_LXI_FLAT))) {
        /* flat: the constant L and the Kf(x) are as good */
        lxi_drop_arrays(out);
        snprintf(out->note, sizeof out->note,
                 "flat: the %s FEM's incremental L varies by %.3g %% (< %.3g %%) over %.4g .. %.4g "
                 "mm and %.4g .. %.4g A (%d solves): the constant L",
                 dev->ops->name, 100 * spread, 100 * VC_DEVICE_LXI_FLAT, y_lo_m * 1e3,
                 y_hi_m * 1e3, i[0], i[ni - 1], out->solves);
        if (!want_l)
            out->note[0] = '\0';
        kf_flat_note(dev, out, want_kf, ni, ks, i);
        return VC_OK;
    }
    if ((st = lxi_fill(dev, out, st, err)) != VC_OK)
        return st;
    if (!keep_l) {
        snprintf(out->note, sizeof out->note,
                 "flat: the %s FEM's incremental L varies by %.3g %% (< %.3g %%) at the probes "
                 "over %.4g .. %.4g mm and %.4g .. %.4g A: the constant L",
                 dev->ops->name, 100 * spread, 100 * VC_DEVICE_LXI_FLAT, y_lo_m * 1e3,
                 y_hi_m * 1e3, i[0], i[ni - 1]);
        if (!want_l)
            out->note[0] = '\0';
        free(out->L_H);
        out->L_H = NULL;
    }
    ks = kf_current_spread(out); /* over every position now */
    if (!want_kf || ni < 2 || ks < VC_DEVICE_LXI_FLAT) {
        kf_flat_note(dev, out, want_kf, ni, ks, i);
        free(out->kf_N_per_A);
        out->kf_N_per_A = NULL;
    }
    return VC_OK;
}
