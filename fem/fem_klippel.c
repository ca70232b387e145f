/* fem_klippel.c - a loudspeaker engineer's large-signal figures from Bl(x) and Le(x)
 * sampled over a stroke (W. Klippel, "Assessment of voice-coil peak displacement
 * X_max", J. Audio Eng. Soc. 51 (2003) 307; "Loudspeaker nonlinearities - causes,
 * parameters, symptoms", JAES 54 (2006) 907): X_Bl where Bl falls to 82 % of its rest
 * value, X_L where Le has changed by 10 % from its rest value, each side, and the
 * symmetry point of Bl(x); the reluctance force by virtual work. */
#include <math.h>

#include "fem/fem.h"

/* Where y crosses `target` walking from i0 in direction dir (linear interpolation),
 * NAN when it does not within the samples. */
static double crossing(const double *x, const double *y, int n, int i0, int dir, double target)
{
    for (int i = i0; i + dir >= 0 && i + dir < n; i += dir) {
        int j = i + dir;
        if ((y[i] - target) * (y[j] - target) <= 0.0 && y[i] != y[j])
            return x[i] + (x[j] - x[i]) * (target - y[i]) / (y[j] - y[i]);
    }
    return NAN;
}

void vc_fem_klippel_limits(const double *x, const double *bl, const double *le, int n, int i0,
                           vc_fem_klippel *k)
{
    k->X_Bl_lo_m = crossing(x, bl, n, i0, -1, 0.82 * bl[i0]);
    k->X_Bl_hi_m = crossing(x, bl, n, i0, +1, 0.82 * bl[i0]);
    double rel[VC_FEM_KLIPPEL_MAX];
    for (int i = 0; i < n && i < VC_FEM_KLIPPEL_MAX; i++)
        rel[i] = le ? fabs(le[i] / le[i0] - 1) : 0.0;
    k->X_L_lo_m = le ? crossing(x, rel, n, i0, -1, 0.10) : (double)NAN;
    k->X_L_hi_m = le ? crossing(x, rel, n, i0, +1, 0.10) : (double)NAN;
    /* the symmetry point at the sweep's largest excursion: the midpoint between the
     * higher end and where Bl comes back to that level on the other side of its peak
     * (Klippel 2006, x_sym: Bl(x_sym - x_p) = Bl(x_sym + x_p)) */
    int imax = 0;
    for (int i = 1; i < n; i++)
        if (bl[i] > bl[imax])
            imax = i;
    int hi_end = bl[0] >= bl[n - 1] ? 0 : n - 1, dir = hi_end == 0 ? +1 : -1;
    double xc = crossing(x, bl, n, imax, dir, bl[hi_end]);
    k->x_sym_m = isnan(xc) ? (double)NAN : 0.5 * (x[hi_end] + xc);
}

void vc_fem_reluctance_force(const double *x, const double *L, const double *i_A, int n,
                             double *F)
{
    /* virtual work at constant current (Woodson & Melcher, Electromechanical Dynamics,
     * 3.1): F = (1/2) i^2 dL/dx, centred differences (one-sided at the ends) */
    for (int k = 0; k < n; k++) {
        int a = k > 0 ? k - 1 : k, b = k < n - 1 ? k + 1 : k;
        F[k] = 0.5 * i_A[k] * i_A[k] * (L[b] - L[a]) / (x[b] - x[a]);
    }
}
