/* dual.h - forward-mode dual numbers with two tangents, for models whose exact
 * partial derivatives with respect to two variables (the coil's h_b and l_b) are
 * carried along with every value (Griewank & Walther, Evaluating Derivatives, 2008, ch. 3). */
#ifndef VC_CORE_DUAL_H
#define VC_CORE_DUAL_H

#include <math.h>

typedef struct {
    double v; /* value */
    double h; /* d/d(first variable) */
    double l; /* d/d(second variable) */
} vc_dual;

static inline vc_dual vc_dual_const(double v) { return (vc_dual){v, 0, 0}; }
static inline vc_dual vc_dual_add(vc_dual a, vc_dual b) { return (vc_dual){a.v + b.v, a.h + b.h, a.l + b.l}; }
static inline vc_dual vc_dual_sub(vc_dual a, vc_dual b) { return (vc_dual){a.v - b.v, a.h - b.h, a.l - b.l}; }
static inline vc_dual vc_dual_scale(vc_dual a, double s) { return (vc_dual){a.v * s, a.h * s, a.l * s}; }
static inline vc_dual vc_dual_mul(vc_dual a, vc_dual b)
{
    return (vc_dual){a.v * b.v, a.h * b.v + a.v * b.h, a.l * b.v + a.v * b.l};
}
static inline vc_dual vc_dual_div(vc_dual a, vc_dual b)
{
    double q = a.v / b.v;
    return (vc_dual){q, (a.h - q * b.h) / b.v, (a.l - q * b.l) / b.v};
}
static inline vc_dual vc_dual_sqrt(vc_dual a)
{
    double s = sqrt(a.v);
    return (vc_dual){s, a.h / (2 * s), a.l / (2 * s)};
}
static inline vc_dual vc_dual_abs(vc_dual a)
{
    return a.v < 0 ? vc_dual_scale(a, -1) : a;
}

#endif
