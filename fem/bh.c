/* bh.c - monotone B-H curves: Steffen spline of H(B), reluctivity nu(B^2), energy.
 *
 * The table (H_k, B_k), k = 0..n-1, starts at (0, 0) with H and B strictly
 * increasing; it is used as given (no smoothing). H(B) is the Steffen spline
 * through it (M. Steffen, "A simple method for monotonic interpolation in one
 * dimension", A&A 239 (1990) 443-450): monotone between the points with
 * strictly positive slopes at them, so dH/dB > 0 and the energy density
 * w(B) = int_0^B H dB' is strictly convex in the vector B. That is what makes the
 * Newton Jacobian nu I + 2 nu'(b) B B^T (b = |B|^2) symmetric positive definite:
 * its eigenvalues are nu = H/B and dH/dB (Jin, FEM in Electromagnetics, 3rd ed.,
 * sec. 4.6; FEMM's Newton scheme).
 *
 * Above the last point B_n the slope dH/dB rises smoothly from the spline's end
 * slope d_n to 1/mu0 (so dB/dH falls to mu0 and never below it):
 *     dH/dB = a - (a - d_n) exp(-u / B_c),  a = 1/mu0, u = B - B_n,
 * with B_c the width of the table's last interval (the remaining polarisation is
 * (1 - mu0 d_n) B_c). A table whose last slope is already flatter than mu0
 * allows continues with slope mu0 exactly. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem.h"

struct vc_fem_bh {
    char name[256];
    int n;
    double *H, *B;
    gsl_spline *spline;       /* H as a function of B */
    double B_last, H_last;
    double d_last;            /* dH/dB at the last point (spline end slope, capped at 1/mu0) */
    double B_c;               /* extrapolation width */
    double nu0_init;          /* dH/dB at B = 0 */
    double w_last;            /* energy density at B_last */
};

/* Validation shared with the file reader: `line` (may be NULL) maps points to
 * source lines for the message. */
vc_status vc_fem_bh_check(const double *H, const double *B, int n, const char *name,
                          const int *line, vc_error *err);

vc_status vc_fem_bh_check(const double *H, const double *B, int n, const char *name,
                          const int *line, vc_error *err)
{
    const char *nm = name ? name : "B-H curve";
    if (n < 3)
        return vc_error_set(err, VC_ERR_INPUT, nm, 0,
                            "B-H table has %d points (need at least 3, starting at (0, 0))", n);
    for (int k = 0; k < n; k++) {
        int ln = line ? line[k] : 0;
        if (!isfinite(H[k]) || !isfinite(B[k]))
            return vc_error_set(err, VC_ERR_INPUT, nm, ln, "B-H point %d is not finite", k + 1);
        if (k == 0 && (H[0] != 0.0 || B[0] != 0.0))
            return vc_error_set(err, VC_ERR_INPUT, nm, ln,
                                "B-H table must start at (0, 0), got (%g A/m, %g T)", H[0], B[0]);
        if (k > 0 && !(H[k] > H[k - 1]))
            return vc_error_set(err, VC_ERR_INPUT, nm, ln,
                                "H must strictly increase: %g A/m after %g A/m (point %d; "
                                "the curve is used as given, not smoothed)",
                                H[k], H[k - 1], k + 1);
        if (k > 0 && !(B[k] > B[k - 1]))
            return vc_error_set(err, VC_ERR_INPUT, nm, ln,
                                "B must strictly increase: %g T after %g T (point %d; "
                                "the curve is used as given, not smoothed)",
                                B[k], B[k - 1], k + 1);
    }
    return VC_OK;
}

/* A measured table (a file) must also be physical, which built-in curves (the ideal
 * iron of the sizing, far above saturation) need not be. */
vc_status vc_fem_bh_check_measured(const double *H, const double *B, int n, const char *name,
                                   const int *line, vc_error *err);

vc_status vc_fem_bh_check_measured(const double *H, const double *B, int n, const char *name,
                                   const int *line, vc_error *err)
{
    const char *nm = name ? name : "B-H curve";
    for (int k = 0; k < n; k++) {
        int ln = line ? line[k] : 0;
        /* no soft iron exceeds about 2.4 T (Fe-Co alloys, Bozorth, Ferromagnetism,
         * ch. 5): a larger value is a table in gauss (1 T = 10^4 G) or kG */
        if (B[k] > 3.0)
            return vc_error_set(err, VC_ERR_INPUT, nm, ln,
                                "B = %g T at point %d is above 3 T, more than any iron carries "
                                "(B in tesla: a table in gauss divides by 10^4)", B[k], k + 1);
        /* iron is ferromagnetic: B/(mu0 H) >= 1 at every point (a curve below the
         * vacuum line has H in the wrong unit, e.g. Oe or A/cm) */
        if (k > 0 && B[k] < VC_FEM_MU0 * H[k])
            return vc_error_set(err, VC_ERR_INPUT, nm, ln,
                                "relative permeability B/(mu0 H) = %.3g below 1 at point %d "
                                "(%g A/m, %g T): H in A/m, B in T", B[k] / (VC_FEM_MU0 * H[k]),
                                k + 1, H[k], B[k]);
    }
    return VC_OK;
}

vc_status vc_fem_bh_new(const double *H_A_per_m, const double *B_T, int n, const char *name,
                        vc_fem_bh **out, vc_error *err)
{
    *out = NULL;
    vc_status st = vc_fem_bh_check(H_A_per_m, B_T, n, name, NULL, err);
    if (st != VC_OK)
        return st;
    vc_fem_bh *c = calloc(1, sizeof *c);
    if (!c)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (B-H curve)");
    snprintf(c->name, sizeof c->name, "%s", name ? name : "B-H curve");
    c->n = n;
    c->H = malloc((size_t)n * sizeof *c->H);
    c->B = malloc((size_t)n * sizeof *c->B);
    c->spline = gsl_spline_alloc(gsl_interp_steffen, (size_t)n);
    if (!c->H || !c->B || !c->spline) {
        vc_fem_bh_free(&c);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (B-H curve)");
    }
    memcpy(c->H, H_A_per_m, (size_t)n * sizeof *c->H);
    memcpy(c->B, B_T, (size_t)n * sizeof *c->B);
    if (gsl_spline_init(c->spline, c->B, c->H, (size_t)n) != GSL_SUCCESS) {
        vc_fem_bh_free(&c);
        return vc_error_set(err, VC_ERR_INTERNAL, name, 0, "GSL Steffen spline set-up failed");
    }
    c->B_last = B_T[n - 1];
    c->H_last = H_A_per_m[n - 1];
    double d = gsl_spline_eval_deriv(c->spline, c->B_last, NULL);
    c->d_last = fmin(d, 1.0 / VC_FEM_MU0);
    c->B_c = B_T[n - 1] - B_T[n - 2];
    c->nu0_init = gsl_spline_eval_deriv(c->spline, 0.0, NULL);
    c->w_last = gsl_spline_eval_integ(c->spline, 0.0, c->B_last, NULL);
    *out = c;
    return VC_OK;
}

void vc_fem_bh_free(vc_fem_bh **c)
{
    if (!c || !*c)
        return;
    gsl_spline_free((*c)->spline);
    free((*c)->H);
    free((*c)->B);
    free(*c);
    *c = NULL;
}

double vc_fem_bh_H(const vc_fem_bh *c, double B_T, double *dH_dB)
{
    double B = fabs(B_T);
    double H, dH;
    if (B <= c->B_last) {
        H = gsl_spline_eval(c->spline, B, NULL);
        dH = gsl_spline_eval_deriv(c->spline, B, NULL);
    } else {
        double a = 1.0 / VC_FEM_MU0, u = B - c->B_last, e = exp(-u / c->B_c);
        H = c->H_last + a * u - (a - c->d_last) * c->B_c * (1.0 - e);
        dH = a - (a - c->d_last) * e;
    }
    if (dH_dB)
        *dH_dB = dH;
    return B_T < 0 ? -H : H;
}

double vc_fem_bh_energy(const vc_fem_bh *c, double B_T)
{
    double B = fabs(B_T);
    if (B <= c->B_last)
        return gsl_spline_eval_integ(c->spline, 0.0, B, NULL);
    double a = 1.0 / VC_FEM_MU0, u = B - c->B_last, Bc = c->B_c;
    return c->w_last + c->H_last * u + 0.5 * a * u * u -
           (a - c->d_last) * Bc * (u - Bc * (1.0 - exp(-u / Bc)));
}

double vc_fem_bh_nu(const vc_fem_bh *c, double B2_T2, double *dnu_dB2)
{
    /* nu = H/B; d nu / d(B^2) = (dH/dB - H/B) / (2 B^2). Below 1e-9 T the
     * quotient loses precision: the limit nu -> dH/dB(0) is used with a zero
     * derivative there (its product with B^2, the Jacobian term, tends to 0). */
    double B = sqrt(fmax(B2_T2, 0.0));
    if (B < 1e-9) {
        if (dnu_dB2)
            *dnu_dB2 = 0.0;
        return c->nu0_init;
    }
    double dH;
    double H = vc_fem_bh_H(c, B, &dH);
    double nu = H / B;
    if (dnu_dB2)
        *dnu_dB2 = (dH - nu) / (2.0 * B * B);
    return nu;
}

double vc_fem_bh_B(const vc_fem_bh *c, double H_A_per_m)
{
    double H = fabs(H_A_per_m);
    /* bracket: H(B) increases without bound (slope >= d_min > 0) */
    double lo = 0.0, hi = c->B_last;
    for (int k = 0; k < 200 && vc_fem_bh_H(c, hi, NULL) < H; k++)
        hi = 2.0 * hi + 1.0;
    double B = 0.5 * (lo + hi);
    for (int it = 0; it < 200; it++) {
        double dH;
        double g = vc_fem_bh_H(c, B, &dH) - H;
        if (g > 0)
            hi = B;
        else
            lo = B;
        double Bn = B - g / dH;
        if (!(Bn > lo && Bn < hi))
            Bn = 0.5 * (lo + hi);
        if (fabs(Bn - B) <= 1e-15 * (1.0 + fabs(B)) || hi - lo <= 1e-15 * (1.0 + hi)) {
            B = Bn;
            break;
        }
        B = Bn;
    }
    return H_A_per_m < 0 ? -B : B;
}

void vc_fem_bh_info(const vc_fem_bh *c, int *n_points, double *H_last, double *B_last)
{
    if (n_points)
        *n_points = c->n;
    if (H_last)
        *H_last = c->H_last;
    if (B_last)
        *B_last = c->B_last;
}
