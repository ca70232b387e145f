/* units.h - physical dimensions and the `value [unit]` parser (SI inside). */
#ifndef VC_CORE_UNITS_H
#define VC_CORE_UNITS_H

#include "core/error.h"

/* The dimensions design keys and CSV columns can have. */
typedef enum {
    VC_DIM_NONE = 0,        /* dimensionless (ratios, counts) */
    VC_DIM_LENGTH,          /* m */
    VC_DIM_MASS,            /* kg */
    VC_DIM_TIME,            /* s */
    VC_DIM_FREQUENCY,       /* Hz */
    VC_DIM_CURRENT,         /* A */
    VC_DIM_VOLTAGE,         /* V */
    VC_DIM_RESISTANCE,      /* ohm */
    VC_DIM_INDUCTANCE,      /* H */
    VC_DIM_FLUX_DENSITY,    /* T */
    VC_DIM_FIELD_STRENGTH,  /* A/m */
    VC_DIM_CURRENT_DENSITY, /* A/m2 */
    VC_DIM_FORCE,           /* N */
    VC_DIM_FORCE_PER_CURRENT, /* N/A (= V s/m) */
    VC_DIM_POWER,           /* W */
    VC_DIM_ENERGY,          /* J */
    VC_DIM_TEMPERATURE,     /* K (absolute; degC accepted) */
    VC_DIM_TEMPERATURE_DIFF,/* K (a difference; degC not accepted as it would be ambiguous) */
    VC_DIM_ANGLE,           /* rad */
    VC_DIM_VELOCITY,        /* m/s */
    VC_DIM_ACCELERATION,    /* m/s2 */
    VC_DIM_STIFFNESS,       /* N/m */
    VC_DIM_DAMPING,         /* N s/m */
    VC_DIM_THERMAL_RESISTANCE, /* K/W */
    VC_DIM_HEAT_CAPACITY,   /* J/K */
    VC_DIM_RESISTIVITY,     /* ohm m */
    VC_DIM_PER_KELVIN,      /* 1/K */
    VC_DIM_DENSITY,         /* kg/m3 */
    VC_DIM_INERTIA,         /* kg m2 */
    VC_DIM_TORQUE,          /* N m */
    VC_DIM_COUNT_
} vc_dim;

/* Name of the dimension ("length") and its SI unit ("m"). */
const char *vc_dim_str(vc_dim d);
const char *vc_dim_si_unit(vc_dim d);

/* Parse `text` as a finite number with an optional unit ("14 mm", "14mm",
 * "5 A/mm2", "20 degC", "1e-3"). A bare number is taken as SI. The unit must
 * belong to `dim`; a dimensionless value takes no unit (or "%" for 1e-2).
 * On failure returns VC_ERR_INPUT with a message saying what was expected
 * (err->file / line are left for the caller to fill). */
vc_status vc_units_parse(const char *text, vc_dim dim, double *si, vc_error *err);

/* The dimension of a unit symbol, and its scale and offset to SI
 * (si = value * scale + offset). Returns 0 if the symbol is unknown. */
int vc_units_lookup(const char *unit, vc_dim *dim, double *scale, double *offset);

/* Format an SI value in the unit `unit` (which must belong to the value's
 * dimension) with %.6g, e.g. "14 mm". Returns the buffer. */
const char *vc_units_format(double si, const char *unit, char *buf, int size);

/* The unit a human reads best for this dimension ("mm" for length, "mH" ...). */
const char *vc_dim_display_unit(vc_dim d);

#endif
