/* units.c - the unit table and the `value [unit]` parser.
 *
 * Every unit is a (symbol, dimension, scale, offset) row: si = v * scale + offset.
 * Only temperatures have an offset (degC). Symbols are case-sensitive (mT is not
 * MT); a few spellings are accepted for the same unit (A/mm2, A/mm^2). */
#include "core/units.h"

#include "core/consts.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *sym;
    vc_dim dim;
    double scale;
    double offset;
} unit_row;

static const unit_row UNITS[] = {
    {"%", VC_DIM_NONE, 1e-2, 0},
    {"m", VC_DIM_LENGTH, 1, 0},
    {"cm", VC_DIM_LENGTH, 1e-2, 0},
    {"mm", VC_DIM_LENGTH, 1e-3, 0},
    {"um", VC_DIM_LENGTH, 1e-6, 0},
    {"\xc2\xb5m", VC_DIM_LENGTH, 1e-6, 0},
    {"in", VC_DIM_LENGTH, 0.0254, 0},
    {"kg", VC_DIM_MASS, 1, 0},
    {"g", VC_DIM_MASS, 1e-3, 0},
    {"mg", VC_DIM_MASS, 1e-6, 0},
    {"s", VC_DIM_TIME, 1, 0},
    {"ms", VC_DIM_TIME, 1e-3, 0},
    {"us", VC_DIM_TIME, 1e-6, 0},
    {"\xc2\xb5s", VC_DIM_TIME, 1e-6, 0},
    {"ns", VC_DIM_TIME, 1e-9, 0},
    {"min", VC_DIM_TIME, 60, 0},
    {"Hz", VC_DIM_FREQUENCY, 1, 0},
    {"kHz", VC_DIM_FREQUENCY, 1e3, 0},
    {"MHz", VC_DIM_FREQUENCY, 1e6, 0},
    {"A", VC_DIM_CURRENT, 1, 0},
    {"mA", VC_DIM_CURRENT, 1e-3, 0},
    {"uA", VC_DIM_CURRENT, 1e-6, 0},
    {"V", VC_DIM_VOLTAGE, 1, 0},
    {"mV", VC_DIM_VOLTAGE, 1e-3, 0},
    {"kV", VC_DIM_VOLTAGE, 1e3, 0},
    {"ohm", VC_DIM_RESISTANCE, 1, 0},
    {"Ohm", VC_DIM_RESISTANCE, 1, 0},
    {"\xce\xa9", VC_DIM_RESISTANCE, 1, 0},
    {"mohm", VC_DIM_RESISTANCE, 1e-3, 0},
    {"mOhm", VC_DIM_RESISTANCE, 1e-3, 0},
    {"kohm", VC_DIM_RESISTANCE, 1e3, 0},
    {"kOhm", VC_DIM_RESISTANCE, 1e3, 0},
    {"H", VC_DIM_INDUCTANCE, 1, 0},
    {"mH", VC_DIM_INDUCTANCE, 1e-3, 0},
    {"uH", VC_DIM_INDUCTANCE, 1e-6, 0},
    {"T", VC_DIM_FLUX_DENSITY, 1, 0},
    {"mT", VC_DIM_FLUX_DENSITY, 1e-3, 0},
    {"G", VC_DIM_FLUX_DENSITY, 1e-4, 0},
    {"A/m", VC_DIM_FIELD_STRENGTH, 1, 0},
    {"kA/m", VC_DIM_FIELD_STRENGTH, 1e3, 0},
    {"A/m2", VC_DIM_CURRENT_DENSITY, 1, 0},
    {"A/m^2", VC_DIM_CURRENT_DENSITY, 1, 0},
    {"A/mm2", VC_DIM_CURRENT_DENSITY, 1e6, 0},
    {"A/mm^2", VC_DIM_CURRENT_DENSITY, 1e6, 0},
    {"N", VC_DIM_FORCE, 1, 0},
    {"mN", VC_DIM_FORCE, 1e-3, 0},
    {"kN", VC_DIM_FORCE, 1e3, 0},
    /* force gauges' units: standard gravity 9.80665 m/s2 (CGPM 1901), the pound
     * 0.45359237 kg (1959 agreement), the ounce 1/16 pound */
    {"gf", VC_DIM_FORCE, 9.80665e-3, 0},
    {"kgf", VC_DIM_FORCE, 9.80665, 0},
    {"lbf", VC_DIM_FORCE, 0.45359237 * 9.80665, 0},
    {"ozf", VC_DIM_FORCE, 0.45359237 * 9.80665 / 16.0, 0},
    {"N/A", VC_DIM_FORCE_PER_CURRENT, 1, 0},
    {"Vs/m", VC_DIM_FORCE_PER_CURRENT, 1, 0},
    {"W", VC_DIM_POWER, 1, 0},
    {"mW", VC_DIM_POWER, 1e-3, 0},
    {"J", VC_DIM_ENERGY, 1, 0},
    {"mJ", VC_DIM_ENERGY, 1e-3, 0},
    {"K", VC_DIM_TEMPERATURE, 1, 0},
    {"degC", VC_DIM_TEMPERATURE, 1, 273.15},
    {"\xc2\xb0""C", VC_DIM_TEMPERATURE, 1, 273.15},
    {"degF", VC_DIM_TEMPERATURE, 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0},
    {"\xc2\xb0""F", VC_DIM_TEMPERATURE, 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0},
    {"K", VC_DIM_TEMPERATURE_DIFF, 1, 0},
    {"rad", VC_DIM_ANGLE, 1, 0},
    {"deg", VC_DIM_ANGLE, VC_PI / 180.0, 0},
    {"m/s", VC_DIM_VELOCITY, 1, 0},
    {"mm/s", VC_DIM_VELOCITY, 1e-3, 0},
    {"m/s2", VC_DIM_ACCELERATION, 1, 0},
    {"m/s^2", VC_DIM_ACCELERATION, 1, 0},
    {"N/m", VC_DIM_STIFFNESS, 1, 0},
    {"N/mm", VC_DIM_STIFFNESS, 1e3, 0},
    {"Ns/m", VC_DIM_DAMPING, 1, 0},
    {"N s/m", VC_DIM_DAMPING, 1, 0},
    {"K/W", VC_DIM_THERMAL_RESISTANCE, 1, 0},
    {"J/K", VC_DIM_HEAT_CAPACITY, 1, 0},
    {"ohm m", VC_DIM_RESISTIVITY, 1, 0},
    {"ohm*m", VC_DIM_RESISTIVITY, 1, 0},
    {"Ohm m", VC_DIM_RESISTIVITY, 1, 0},
    {"1/K", VC_DIM_PER_KELVIN, 1, 0},
    {"kg/m3", VC_DIM_DENSITY, 1, 0},
    {"kg/m^3", VC_DIM_DENSITY, 1, 0},
    {"g/cm3", VC_DIM_DENSITY, 1e3, 0},
    {"kg m2", VC_DIM_INERTIA, 1, 0},
    {"kg*m2", VC_DIM_INERTIA, 1, 0},
    {"g cm2", VC_DIM_INERTIA, 1e-7, 0},
    {"N m", VC_DIM_TORQUE, 1, 0},
    {"N*m", VC_DIM_TORQUE, 1, 0},
    {"Nm", VC_DIM_TORQUE, 1, 0},
    {"N mm", VC_DIM_TORQUE, 1e-3, 0},
};
enum { N_UNITS = sizeof UNITS / sizeof UNITS[0] };

static const struct {
    const char *name, *si, *display;
} DIMS[VC_DIM_COUNT_] = {
    [VC_DIM_NONE] = {"dimensionless", "", ""},
    [VC_DIM_LENGTH] = {"length", "m", "mm"},
    [VC_DIM_MASS] = {"mass", "kg", "g"},
    [VC_DIM_TIME] = {"time", "s", "ms"},
    [VC_DIM_FREQUENCY] = {"frequency", "Hz", "kHz"},
    [VC_DIM_CURRENT] = {"current", "A", "A"},
    [VC_DIM_VOLTAGE] = {"voltage", "V", "V"},
    [VC_DIM_RESISTANCE] = {"resistance", "ohm", "ohm"},
    [VC_DIM_INDUCTANCE] = {"inductance", "H", "mH"},
    [VC_DIM_FLUX_DENSITY] = {"flux density", "T", "T"},
    [VC_DIM_FIELD_STRENGTH] = {"field strength", "A/m", "kA/m"},
    [VC_DIM_CURRENT_DENSITY] = {"current density", "A/m2", "A/mm2"},
    [VC_DIM_FORCE] = {"force", "N", "N"},
    [VC_DIM_FORCE_PER_CURRENT] = {"force constant", "N/A", "N/A"},
    [VC_DIM_POWER] = {"power", "W", "W"},
    [VC_DIM_ENERGY] = {"energy", "J", "J"},
    [VC_DIM_TEMPERATURE] = {"temperature", "K", "degC"},
    [VC_DIM_TEMPERATURE_DIFF] = {"temperature difference", "K", "K"},
    [VC_DIM_ANGLE] = {"angle", "rad", "deg"},
    [VC_DIM_VELOCITY] = {"velocity", "m/s", "m/s"},
    [VC_DIM_ACCELERATION] = {"acceleration", "m/s2", "m/s2"},
    [VC_DIM_STIFFNESS] = {"stiffness", "N/m", "N/m"},
    [VC_DIM_DAMPING] = {"damping", "N s/m", "N s/m"},
    [VC_DIM_THERMAL_RESISTANCE] = {"thermal resistance", "K/W", "K/W"},
    [VC_DIM_HEAT_CAPACITY] = {"heat capacity", "J/K", "J/K"},
    [VC_DIM_RESISTIVITY] = {"resistivity", "ohm m", "ohm m"},
    [VC_DIM_PER_KELVIN] = {"temperature coefficient", "1/K", "1/K"},
    [VC_DIM_DENSITY] = {"density", "kg/m3", "kg/m3"},
    [VC_DIM_INERTIA] = {"moment of inertia", "kg m2", "kg m2"},
    [VC_DIM_TORQUE] = {"torque", "N m", "N m"},
};

const char *vc_dim_str(vc_dim d)
{
    return (d >= 0 && d < VC_DIM_COUNT_) ? DIMS[d].name : "?";
}

const char *vc_dim_si_unit(vc_dim d)
{
    return (d >= 0 && d < VC_DIM_COUNT_) ? DIMS[d].si : "?";
}

const char *vc_dim_display_unit(vc_dim d)
{
    return (d >= 0 && d < VC_DIM_COUNT_) ? DIMS[d].display : "?";
}

/* Look the symbol up for a given dimension first (K is both a temperature and a
 * difference), then any dimension. */
static const unit_row *find(const char *sym, vc_dim want)
{
    const unit_row *any = NULL;
    for (int i = 0; i < N_UNITS; i++) {
        if (strcmp(UNITS[i].sym, sym) != 0)
            continue;
        if (UNITS[i].dim == want)
            return &UNITS[i];
        if (!any)
            any = &UNITS[i];
    }
    return any;
}

int vc_units_lookup(const char *unit, vc_dim *dim, double *scale, double *offset)
{
    const unit_row *u = find(unit, VC_DIM_COUNT_);
    if (!u)
        return 0;
    if (dim)
        *dim = u->dim;
    if (scale)
        *scale = u->scale;
    if (offset)
        *offset = u->offset;
    return 1;
}

/* The units of one dimension as "mm, m, ..." for messages. */
static void list_units(vc_dim dim, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < N_UNITS; i++) {
        if (UNITS[i].dim != dim)
            continue;
        size_t used = strlen(buf);
        if (used + strlen(UNITS[i].sym) + 3 >= size)
            break;
        snprintf(buf + used, size - used, "%s%s", used ? ", " : "", UNITS[i].sym);
    }
}

vc_status vc_units_parse(const char *text, vc_dim dim, double *si, vc_error *err)
{
    while (isspace((unsigned char)*text))
        text++;
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text) {
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "'%s' is not a number%s%s", text,
                            dim == VC_DIM_NONE ? "" : " with a unit of ",
                            dim == VC_DIM_NONE ? "" : vc_dim_str(dim));
    }
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "'%s' is not a finite number", text);
    /* strtod accepts "nan", "inf" and hex floats: refuse the first two above;
     * hex floats are harmless. The unit is what follows, trimmed. */
    char unit[48];
    while (isspace((unsigned char)*end))
        end++;
    size_t n = strlen(end);
    while (n > 0 && isspace((unsigned char)end[n - 1]))
        n--;
    if (n >= sizeof unit)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "unit '%.*s' is not known", (int)n, end);
    memcpy(unit, end, n);
    unit[n] = '\0';
    if (n == 0) {
        *si = v;
        return VC_OK;
    }
    const unit_row *u = find(unit, dim);
    if (!u) {
        char known[256];
        list_units(dim, known, sizeof known);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "unit '%s' is not known (expected a %s%s%s%s)", unit, vc_dim_str(dim),
                            known[0] ? ": " : "", known, known[0] ? "" : " value with no unit");
    }
    if (u->dim != dim) {
        char known[256];
        list_units(dim, known, sizeof known);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "'%s' is a %s, expected a %s%s%s%s", unit, vc_dim_str(u->dim),
                            vc_dim_str(dim), known[0] ? " (" : " (no unit)", known,
                            known[0] ? ")" : "");
    }
    *si = v * u->scale + u->offset;
    return VC_OK;
}

const char *vc_units_format(double si, const char *unit, char *buf, int size)
{
    const unit_row *u = find(unit, VC_DIM_COUNT_);
    if (!u || unit[0] == '\0')
        snprintf(buf, (size_t)size, "%.6g", si);
    else
        snprintf(buf, (size_t)size, "%.6g %s", (si - u->offset) / u->scale, unit);
    return buf;
}
