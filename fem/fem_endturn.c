/* fem_endturn.c - the end-turn inductance of the flat rectangular coil (closed forms).
 *
 * Method. The 2-D FEM gives the inductance per metre of the two active bundles.
 * The coil is a flat rectangular winding: every turn is a rectangle, the turns
 * nested in the plane of the coil (a turn at depth u from the former, 0 <= u <=
 * h_b, spans window + 2u between its active sides and is l - h_b + 2u long, so
 * the mean turn is 2 (l + window + h_b) as in src/actuator) and stacked across
 * the bundle's thickness l_b. The end turns run in air beyond the magnets and
 * iron. In air such a winding's inductance follows from partial inductances of
 * straight filaments (Grover, "Inductance Calculations", 1946, ch. 5; Ruehli,
 * IBM J. Res. Dev. 16 (1972) 470; Paul, "Inductance: Loop and Partial", 2010,
 * ch. 5): the bundle cross-section h_b x l_b is split into ny x nx cells, each
 * a rectangular filament loop carrying N / (ny nx) turns, and
 *
 *   L_3D = (N / n)^2 sum_ij M_ij,  M_ij = sum over the sides of loops i and j
 *          of +- Mpar (parallel sides; perpendicular ones do not couple),
 *   Mpar = mu0 / (4 pi) [F(a2 - b1) + F(a1 - b2) - F(a1 - b1) - F(a2 - b2)],
 *   F(u) = u asinh(u / d) - sqrt(u^2 + d^2),
 *
 * the mutual inductance of parallel filaments [a1, a2] and [b1, b2] at distance
 * d (Grover eq. 5.4 and its unequal-length form), with d the geometric mean
 * distance of a cell from itself, 0.2235 (dh + dt) (Grover ch. 3), for a loop's
 * own sides. The same loops, infinitely long, have the 2-D inductance per metre
 * L' = (N / n)^2 sum_ij mu0 / pi ln(d_ij,opposite / d_ij,same), and the end-turn
 * term is what the finite winding has beyond l times that:
 *
 *   L_end = L_3D - l L',
 *
 * the two end windings and the active sides' end effects. It tends to a constant
 * as l grows and is added to the FEM's L, which keeps the iron's effect along
 * the active length. The single-loop form (all turns one loop with the bundle's
 * GMD, vc_fem_loop_L) is the thin-bundle limit; the nesting adds about 25 % to
 * the end term of the default coil. */
#include <math.h>

#include "fem/fem_int.h"

/* Grover eq. 5.4: mutual partial inductance of parallel filaments, length a, distance d. */
static double partial_M(double a, double d)
{
    double r = sqrt(a * a + d * d);
    return VC_FEM_MU0 / (2.0 * M_PI) * (a * log((a + r) / d) - r + d);
}

static double grover_F(double u, double d)
{
    return u * asinh(u / d) - sqrt(u * u + d * d);
}

/* Parallel filaments [a1, a2] and [b1, b2] (same direction) at distance d. */
static double parallel_M(double a1, double a2, double b1, double b2, double d)
{
    return VC_FEM_MU0 / (4.0 * M_PI) *
           (grover_F(a2 - b1, d) + grover_F(a1 - b2, d) - grover_F(a1 - b1, d) -
            grover_F(a2 - b2, d));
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

/* One filament loop: x across the bundle, half-span y (active sides at +-y),
 * half-length z (end sides at +-z). */
typedef struct {
    double x, y, z;
} loop_fil;

/* M_ij of two loops, 3-D, and their 2-D coupling per metre (through *m2d). */
static double loop_pair(const loop_fil *p, const loop_fil *q, double self_d, double *m2d)
{
    double dx = p->x - q->x, same = p == q ? self_d : hypot(p->y - q->y, dx);
    double opp = hypot(p->y + q->y, dx);
    double dz_same = p == q ? self_d : hypot(p->z - q->z, dx), dz_opp = hypot(p->z + q->z, dx);
    /* active sides along z: same side +, opposite sides - (currents opposed); two pairs */
    double mz = 2.0 * (parallel_M(-p->z, p->z, -q->z, q->z, same) -
                       parallel_M(-p->z, p->z, -q->z, q->z, opp));
    /* end sides along y, at z = +-z */
    double my = 2.0 * (parallel_M(-p->y, p->y, -q->y, q->y, dz_same) -
                       parallel_M(-p->y, p->y, -q->y, q->y, dz_opp));
    *m2d = VC_FEM_MU0 / M_PI * log(opp / same);
    return mz + my;
}

double vc_fem_end_turn_L_n(double turns, double length_m, double window_m, double h_m,
                           double t_m, int ny)
{
    enum { NMAX = 64 };
    if (ny < 1)
        ny = 1;
    if (ny > NMAX)
        ny = NMAX;
    int nx = (int)lround(ny * t_m / h_m);
    nx = nx < 1 ? 1 : nx > NMAX ? NMAX : nx;
    double dh = h_m / ny, dt = t_m / nx, self_d = vc_fem_rect_gmd(dh, dt);
    static const int cap = NMAX * NMAX;
    loop_fil fil[NMAX * NMAX];
    int n = 0;
    for (int iy = 0; iy < ny; iy++)
        for (int ix = 0; ix < nx && n < cap; ix++) {
            double u = (iy + 0.5) * dh; /* depth from the former */
            fil[n].x = -0.5 * t_m + (ix + 0.5) * dt;
            fil[n].y = 0.5 * window_m + u;
            fil[n].z = 0.5 * (length_m - h_m) + u;
            n++;
        }
    double L3 = 0.0, L2 = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = i; j < n; j++) {
            double m2, m3 = loop_pair(&fil[i], &fil[j], self_d, &m2);
            double w = i == j ? 1.0 : 2.0; /* M_ij = M_ji */
            L3 += w * m3;
            L2 += w * m2;
        }
    double k = turns / n;
    return k * k * (L3 - length_m * L2);
}

double vc_fem_end_turn_L(double turns, double length_m, double window_m, double h_m, double t_m)
{
    /* 32 cells over the height: within 0.2 % of 64 on the default coil */
    return vc_fem_end_turn_L_n(turns, length_m, window_m, h_m, t_m, 32);
}
