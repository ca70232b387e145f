/* test_units.c - the `value [unit]` parser against a table of known conversions
 * and of inputs it must refuse. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "core/units.h"
#include "testutil.h"

typedef struct {
    const char *text;
    vc_dim dim;
    double si;
} good_case;

/* Expected SI values written out by hand (exact decimal scalings). */
static const good_case GOOD[] = {
    {"14 mm", VC_DIM_LENGTH, 0.014},
    {"14mm", VC_DIM_LENGTH, 0.014},
    {"  2.5 cm ", VC_DIM_LENGTH, 0.025},
    {"330 um", VC_DIM_LENGTH, 330e-6},
    {"0.1", VC_DIM_LENGTH, 0.1},
    {"-3 mm", VC_DIM_LENGTH, -0.003},
    {"750 mT", VC_DIM_FLUX_DENSITY, 0.75},
    {"7500 G", VC_DIM_FLUX_DENSITY, 0.75},
    {"1.3 T", VC_DIM_FLUX_DENSITY, 1.3},
    {"500 mA", VC_DIM_CURRENT, 0.5},
    {"5 A/mm2", VC_DIM_CURRENT_DENSITY, 5e6},
    {"5 A/mm^2", VC_DIM_CURRENT_DENSITY, 5e6},
    {"3 A/m2", VC_DIM_CURRENT_DENSITY, 3},
    {"15 V", VC_DIM_VOLTAGE, 15},
    {"120 mV", VC_DIM_VOLTAGE, 0.12},
    {"12.6 ohm", VC_DIM_RESISTANCE, 12.6},
    {"250 mohm", VC_DIM_RESISTANCE, 0.25},
    {"10.6 mH", VC_DIM_INDUCTANCE, 10.6e-3},
    {"47 uH", VC_DIM_INDUCTANCE, 47e-6},
    {"65 g", VC_DIM_MASS, 0.065},
    {"0.07 kg", VC_DIM_MASS, 0.07},
    {"50 N", VC_DIM_FORCE, 50},
    {"250 mN", VC_DIM_FORCE, 0.25},
    {"20 ms", VC_DIM_TIME, 0.02},
    {"43 us", VC_DIM_TIME, 43e-6},
    {"23 kHz", VC_DIM_FREQUENCY, 23000},
    {"100 Hz", VC_DIM_FREQUENCY, 100},
    {"220 mW", VC_DIM_POWER, 0.22},
    {"36 mJ", VC_DIM_ENERGY, 0.036},
    {"0.11 J", VC_DIM_ENERGY, 0.11},
    {"300 K", VC_DIM_TEMPERATURE, 300},
    {"20 degC", VC_DIM_TEMPERATURE, 293.15},
    {"-40 degC", VC_DIM_TEMPERATURE, 233.15},
    {"35.72 N/A", VC_DIM_FORCE_PER_CURRENT, 35.72},
    {"180 deg", VC_DIM_ANGLE, 3.14159265358979323846},
    {"0.5 rad", VC_DIM_ANGLE, 0.5},
    {"80 kA/m", VC_DIM_FIELD_STRENGTH, 80000},
    {"950 A/m", VC_DIM_FIELD_STRENGTH, 950},
    {"5 %", VC_DIM_NONE, 0.05},
    {"0.5", VC_DIM_NONE, 0.5},
    {"10 K", VC_DIM_TEMPERATURE_DIFF, 10},
};

static void test_good(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof GOOD / sizeof GOOD[0]; i++) {
        double v = -1;
        vc_error err;
        vc_error_clear(&err);
        vc_status s = vc_units_parse(GOOD[i].text, GOOD[i].dim, &v, &err);
        if (s != VC_OK)
            fail_msg("'%s': %s", GOOD[i].text, err.msg);
        if (vc_test_reldiff(v, GOOD[i].si) > 1e-14)
            fail_msg("'%s' gave %.17g, expected %.17g", GOOD[i].text, v, GOOD[i].si);
    }
}

typedef struct {
    const char *text;
    vc_dim dim;
    const char *msg_has; /* a phrase the message must contain */
} bad_case;

static const bad_case BAD[] = {
    {"14 A", VC_DIM_LENGTH, "is a current, expected a length"},
    {"14 mA", VC_DIM_LENGTH, "expected a length"},
    {"5 A/mm2", VC_DIM_CURRENT, "expected a current"},
    {"14 furlong", VC_DIM_LENGTH, "not known"},
    {"14 MM", VC_DIM_LENGTH, "not known"},
    {"abc", VC_DIM_LENGTH, "not a number"},
    {"", VC_DIM_LENGTH, "not a number"},
    {"nan", VC_DIM_LENGTH, "not a finite number"},
    {"inf mm", VC_DIM_LENGTH, "not a finite number"},
    {"1e999 mm", VC_DIM_LENGTH, "not a finite number"},
    {"14 mm mm", VC_DIM_LENGTH, "not known"},
    {"20 degC", VC_DIM_TEMPERATURE_DIFF, "expected a temperature difference"},
    {"3 mm", VC_DIM_NONE, "expected a dimensionless"},
};

static void test_bad(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof BAD / sizeof BAD[0]; i++) {
        double v = 0;
        vc_error err;
        vc_error_clear(&err);
        vc_status s = vc_units_parse(BAD[i].text, BAD[i].dim, &v, &err);
        if (s != VC_ERR_INPUT)
            fail_msg("'%s' accepted as %g", BAD[i].text, v);
        if (!strstr(err.msg, BAD[i].msg_has))
            fail_msg("'%s': message '%s' lacks '%s'", BAD[i].text, err.msg, BAD[i].msg_has);
    }
}

/* Formatting then parsing returns the value (%.6g: 6 significant digits). */
static void test_format_round_trip(void **state)
{
    (void)state;
    char buf[64];
    double v = 0;
    vc_error err;
    vc_units_format(0.0198, "mm", buf, sizeof buf);
    assert_string_equal(buf, "19.8 mm");
    assert_int_equal(vc_units_parse(buf, VC_DIM_LENGTH, &v, &err), VC_OK);
    assert_true(vc_test_reldiff(v, 0.0198) < 1e-12);
    vc_units_format(293.15, "degC", buf, sizeof buf);
    assert_string_equal(buf, "20 degC");
    vc_dim d;
    double scale, off;
    assert_true(vc_units_lookup("mH", &d, &scale, &off));
    assert_int_equal(d, VC_DIM_INDUCTANCE);
    assert_true(scale == 1e-3 && off == 0);
    assert_false(vc_units_lookup("parsec", &d, &scale, &off));
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good),
        cmocka_unit_test(test_bad),
        cmocka_unit_test(test_format_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
