/* fem_endeffect.c - the planar force constant corrected for the key's ends: the
 * turns' straight parts against the magnets' length along the key, and the fringe
 * field beyond the magnets' ends (docs/fem.md, "Kf along the key").
 *
 * The planar Kf = l int J Bx dS assumes every turn's straight part, of the mean
 * length l, lies in the 2-D field. The winding nests in its plane (fem_endturn.c):
 * the turn at height u above the bundle's inner edge (u = 0 .. h_b) has straight
 * parts l - h_b + 2u long, from 80.2 to 119.8 mm on grand_key, against magnets of
 * length L_m. Along the key the gap field is B(y, z) ~ B2D(y) b(z): b = 1 in the
 * magnets' middle and falls at their ends. The end along z has the cross-section's
 * own end along y: at the magnets' top the magnets and the iron end together, with
 * the same gap e and magnet thickness D. So b(z) near each end is taken from the
 * planar solution itself, the bundle-wide mean Bx about the magnets' top end over
 * -+h_m/2 with a local plateau (below), and 1 nearer the middle. Each turn's force
 * is I B2D(y_u) int b(z)
 * dz over its straight parts, the upper one at y_u and the lower one (opposite current)
 * at y'_u, so with w_u = B2D(y_u) - B2D(y'_u)
 *
 *     Kf / Kf_planar = sum_u w_u int_{-s_u/2}^{s_u/2} b dz / (l sum_u w_u).
 *
 * A displaced coil moves its two bundles differently against the magnets; both are
 * summed, so Kf(x) along the key stays even in x for a design even in y.
 *
 * The end turns (across the window at z = -+s/2) carry opposite currents at the two
 * ends in the same field: their forces cancel. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fem/fem_int.h"

enum { NX = 9, NU = 64, ND = 400 };

/* The mean Bx across the bundle [x0, x1] at height y (NAN outside the mesh). */
static vc_status bundle_Bx(vc_fem *f, const vc_fem_end_in *in, double y, double *Bx,
                           vc_error *err)
{
    double B[2 * NX];
    vc_status st = vc_fem_B_line(f, in->bundle_x_m[0], y, in->bundle_x_m[1], y, NX, NULL, B, err);
    double s = 0.0;
    for (int k = 0; k < NX; k++) /* trapezoid */
        s += (k == 0 || k == NX - 1 ? 0.5 : 1.0) * B[2 * k];
    *Bx = s / (NX - 1);
    return st;
}

/* int_0^t b(z) dz, b = 1 below z_a = L_m/2 - h_m/2, then the end profile fb sampled at
 * z_a + k dd (k = 0..ND-1; 0 beyond). */
static double half_integral(double t, double z_a, double dd, const double *fb)
{
    if (t <= z_a)
        return t;
    double s = z_a, z = z_a;
    for (int k = 0; k + 1 < ND && z < t; k++, z += dd) {
        double h = fmin(dd, t - z), a = fb[k], b = fb[k + 1];
        double bt = a + (b - a) * h / dd;
        s += 0.5 * (a + bt) * h;
    }
    return s;
}

vc_status vc_fem_end_effect(vc_fem *f, const vc_fem_end_in *in, vc_fem_end_out *out,
                            vc_error *err)
{
    memset(out, 0, sizeof *out);
    const double hm = in->magnet_height_m, Lm = in->magnet_length_m, l = in->active_length_m;
    const double hb = in->bundle_y_m[1] - in->bundle_y_m[0];
    if (!(hm > 0 && Lm > hm && l > hb && hb > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "end effect: magnet length %g m must exceed the magnet height %g m, "
                            "the active length %g m the bundle height %g m", Lm, hm, l, hb);
    /* the end profile over d = -h_m/2 .. h_m/2 about the magnets' end, the plateau
     * taken locally: b(d) = B(d) / (B(d) + B(-d)) (an end is a step smoothed by a
     * symmetric kernel, so b(d) + b(-d) = 1; this removes the slow variation of the
     * cross-section's field along y that is not the end's), b(-d) = 1 - b(d) */
    double dd = hm / (ND - 1), fb[ND];
    vc_status st = VC_OK;
    for (int k = 0; k < ND / 2 && st == VC_OK; k++) {
        double d = (ND - 1 - 2 * k) * dd / 2, bo, bi; /* the outer sample at +d, inner -d */
        if ((st = bundle_Bx(f, in, in->magnet_top_y_m + d, &bo, err)) != VC_OK ||
            (st = bundle_Bx(f, in, in->magnet_top_y_m - d, &bi, err)) != VC_OK)
            break;
        bo = isfinite(bo) ? bo : 0.0;
        double b = bo + bi != 0.0 ? bo / (bo + bi) : 0.0;
        fb[ND - 1 - k] = b;
        fb[k] = 1.0 - b;
    }
    if (st != VC_OK)
        return st;
    double z_a = 0.5 * (Lm - hm), num = 0.0, den = 0.0;
    for (int k = 0; k < NU; k++) { /* midpoint rule over the turns' heights */
        double u = (k + 0.5) * hb / NU, wu, wl, s = l - hb + 2 * u, yl = in->lower_y_m[1] - u;
        if ((st = bundle_Bx(f, in, in->bundle_y_m[0] + u, &wu, err)) != VC_OK ||
            (st = bundle_Bx(f, in, in->lower_mirrored ? -yl : yl, &wl, err)) != VC_OK)
            return st;
        double w = wu - (in->lower_mirrored ? -wl : wl);
        num += w * 2 * half_integral(0.5 * s, z_a, dd, fb);
        den += w * l;
    }
    out->factor = num / den;
    out->b_end = fb[ND / 2];
    return VC_OK;
}
