/* fem_endturn.c - the end-turn inductance of the flat rectangular coil (closed form).
 *
 * Method. The 2-D FEM gives the inductance per metre of the two active bundles;
 * the coil is a rectangle of N turns: two active sides of length l (the depth of
 * the cut) joined at each end by an end turn of span s = window + h_b (bundle
 * centre to bundle centre, the mean turn of src/actuator: 2 (l + s)). The
 * end turns run in air outside the magnets and iron. In air the loop's
 * inductance follows from partial inductances (Grover, "Inductance
 * Calculations", 1946, ch. 5, eqs. for straight conductors; Ruehli, IBM J. Res.
 * Dev. 16 (1972) 470; Paul, "Inductance: Loop and Partial", 2010, sec. 5.5):
 *
 *   L_loop = 2 [Lp(l) + Lp(s) - Mp(l, s) - Mp(s, l)],
 *   Mp(a, d) = mu0 / (2 pi) [a ln((a + sqrt(a^2 + d^2)) / d) - sqrt(a^2 + d^2) + d],
 *
 * the mutual partial inductance of two parallel filaments of length a at
 * distance d (Grover eq. 5.4), and Lp(a) = Mp(a, R) the self partial
 * inductance of a side whose cross-section has the geometric mean distance R
 * (Grover ch. 5: a conductor is a filament at its GMD from itself). For a
 * rectangle h x t, R = 0.2235 (h + t) (Grover ch. 3, table of GMDs; within 0.5 %
 * of the exact value for any aspect ratio). All N turns share the bundle's
 * cross-section, so the coil's inductance is N^2 L_loop.
 *
 * The same two active sides, infinitely long, have the 2-D inductance per metre
 * mu0 / pi ln(s / R) (the limit of 2 [Lp(l) - Mp(l, s)] / l). The end-turn term
 * is what the finite loop has beyond l times that:
 *
 *   L_end = N^2 [L_loop(l, s, R) - l mu0 / pi ln(s / R)],
 *
 * which tends to a constant as l grows (the two ends and their coupling to the
 * active sides' ends), so that L = L_2D,FEM + L_end keeps the iron's effect on
 * the active length and adds the end turns in air. */
#include <math.h>

#include "fem/fem_int.h"

/* Grover eq. 5.4: mutual partial inductance of parallel filaments, length a, distance d. */
static double partial_M(double a, double d)
{
    double r = sqrt(a * a + d * d);
    return VC_FEM_MU0 / (2.0 * M_PI) * (a * log((a + r) / d) - r + d);
}

double vc_fem_rect_gmd(double h_m, double t_m)
{
    return 0.2235 * (h_m + t_m);
}

double vc_fem_loop_L(double a_m, double b_m, double gmd_m)
{
    return 2.0 * (partial_M(a_m, gmd_m) + partial_M(b_m, gmd_m) - partial_M(a_m, b_m) -
                  partial_M(b_m, a_m));
}

double vc_fem_end_turn_L(double turns, double length_m, double span_m, double h_m, double t_m)
{
    double R = vc_fem_rect_gmd(h_m, t_m);
    double loop = vc_fem_loop_L(length_m, span_m, R);
    return turns * turns * (loop - length_m * VC_FEM_MU0 / M_PI * log(span_m / R));
}
