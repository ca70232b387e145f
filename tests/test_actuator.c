/* test_actuator.c - the analytic model against hand calculations, and its exact
 * derivatives against central finite differences. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "actuator/actuator.h"
#include "testutil.h"

/* The paper's prototype (Table 2), by hand:
 *   h_b = 19.8 mm, l_b = 2.1 mm, N = 218, w = 14 mm, g = 1 mm, l = 100 mm,
 *   window = 3 mm, d = 0.33 mm, rho20 = 1.7241e-8 ohm m at 20 degC,
 *   density 8890 kg/m3, Br = 1.3 T, mu_rec = 1.05.
 *   e = 2.1 + 2 * 1 = 4.1 mm
 *   D = (14 - 4.1) / 2 = 4.95 mm
 *   B = 1.3 / (1 + 1.05 * 4.1 / 9.9) = 1.3 / 1.4348485 = 0.9060190 T
 *   A_w = pi 0.33^2 / 4 = 0.08552986 mm2
 *   l_turn = 2 (100 + 3 + 19.8) = 245.6 mm; wire = 218 * 0.2456 = 53.5408 m
 *   R = 1.7241e-8 * 53.5408 / 8.552986e-8 = 10.79269 ohm      (Table 2: 10.78)
 *   m_cu = 8890 * 53.5408 * 8.552986e-8 = 0.04071031 kg
 *   Kf = 2 * 218 * 0.1 * 0.9060190 = 39.50243 N/A
 *   with B = 0.75 T (the paper's FEM field): Kf = 2 * 218 * 0.1 * 0.75 = 32.7 (Table 2)
 *   g_eff = 4.1 + 2 * 4.95 / 1.05 = 13.528571 mm
 *   L = 4 pi 1e-7 * 218^2 * 0.1 * (3 + 2 * 19.8 / 3) / 13.528571
 *     = 5.972040e-3 * 16.2 / 13.528571 = 7.151316e-3 H
 *   i at 5 A/mm2 = 5 * 41.58 / 218 = 0.9536697 A; copper j = 0.9536697 / 0.08552986 = 11.15014 A/mm2
 * Paper formula (eq. 6): B = 1.3 / (1 + 4.1 / 4.95) = 1.3 / 1.8282828 = 0.7110497 T
 * Auto turns: floor(0.5 * 41.58 / 0.08552986) = floor(243.07) = 243. */
static vc_actuator_params paper_params(void)
{
    vc_actuator_params p;
    memset(&p, 0, sizeof p);
    p.width_m = 0.014;
    p.clearance_m = 0.001;
    p.length_m = 0.1;
    p.window_m = 0.003;
    p.fill_factor = 0.5;
    p.wire_d_m = 0.33e-3;
    p.turns = 218;
    p.br_T = 1.3;
    p.mu_rec = 1.05;
    p.flux_factor = 1.0;
    p.b_formula = VC_B_CIRCUIT;
    p.rho20_ohm_m = 1.7241e-8;
    p.alpha_per_K = 0.00393;
    p.temperature_K = 293.15;
    p.density_kg_per_m3 = 8890;
    p.j_design_A_per_m2 = 5e6;
    return p;
}

#define CLOSE(a, b, tol) \
    do { \
        double a_ = (a), b_ = (b); \
        if (vc_test_reldiff(a_, b_) > (tol)) \
            fail_msg("%s = %.9g, hand value %.9g", #a, a_, b_); \
    } while (0)

static void test_hand_calculation(void **state)
{
    (void)state;
    vc_actuator_params p = paper_params();
    vc_actuator a;
    vc_error err;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    /* hand values carry 7 significant digits */
    CLOSE(a.e_m, 4.1e-3, 1e-12);
    CLOSE(a.D_m, 4.95e-3, 1e-12);
    assert_true(fabs(a.width_margin_m) < 1e-15);
    CLOSE(a.B_T, 0.9060190, 2e-7);
    CLOSE(a.A_wire_m2, 8.552986e-8, 1e-6);
    CLOSE(a.l_turn_m, 0.2456, 1e-12);
    CLOSE(a.wire_length_m, 53.5408, 1e-12);
    CLOSE(a.R_ohm, 10.79269, 1e-6);
    CLOSE(a.mass_cu_kg, 0.04071031, 1e-6);
    CLOSE(a.mass_kg, 0.04071031, 1e-6);
    CLOSE(a.Kf_N_per_A, 39.50243, 1e-6);
    CLOSE(a.L_H, 7.151316e-3, 1e-6);
    CLOSE(a.i_design_A, 0.9536697, 1e-6);
    CLOSE(a.j_wire_design_A_per_m2, 11.15014e6, 1e-6);
    CLOSE(a.i_per_N_A, 1 / 39.50243, 1e-6);
    CLOSE(a.R_over_Kf2, 10.79269 / (39.50243 * 39.50243), 2e-6);

    /* The paper's FEM field reproduces Table 2's 32.7 N/A. */
    p.flux_factor = 0.75 / 0.9060190;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.Kf_N_per_A, 32.7, 1e-6);

    p = paper_params();
    p.b_formula = VC_B_PAPER;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.B_T, 0.7110497, 2e-7);

    p = paper_params();
    p.turns = 0;
    p.turns_floor = 1;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    assert_true(a.N == 243.0);

    /* Copper at 60 degC: R scales by 1 + 0.00393 * 40 = 1.1572. */
    p = paper_params();
    p.temperature_K = 333.15;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.R_ohm, 10.79269 * 1.1572, 1e-6);

    /* A fixed, thinner magnet leaves a width margin: 14 - (2 * 4 + 4.1) = 1.9 mm. */
    p = paper_params();
    p.magnet_thickness_m = 0.004;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.width_margin_m, 1.9e-3, 1e-9);
    /* B = 1.3 / (1 + 1.05 * 4.1 / 8) = 1.3 / 1.538125 = 0.8451849 */
    CLOSE(a.B_T, 0.8451849, 2e-7);
}

/* Independent of N: R / Kf^2 (the E_j figure) must not change with the turns. */
static void test_r_over_kf2_independent_of_turns(void **state)
{
    (void)state;
    vc_actuator_params p = paper_params();
    vc_actuator a, b;
    vc_error err;
    p.turns = 0;
    p.turns_floor = 0;
    p.wire_d_m = 0.33e-3;
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &a, NULL, NULL, &err), VC_OK);
    p.wire_d_m = 0.2e-3; /* many more turns of thinner wire at the same fill */
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.0021, &b, NULL, NULL, &err), VC_OK);
    assert_true(b.N > 2.5 * a.N);
    CLOSE(b.R_over_Kf2, a.R_over_Kf2, 1e-12);
    CLOSE(b.mass_cu_kg, a.mass_cu_kg, 1e-12);
}

/* Central differences with step 1e-7 m (truncation ~ h^2 f''' / 6, rounding
 * ~ eps f / h): relative agreement to 1e-6 for every output. */
static void check_fd(const vc_actuator_params *p, double hb, double lb)
{
    vc_actuator a, dh, dl, ap, am;
    vc_error err;
    assert_int_equal(vc_actuator_eval(p, hb, lb, &a, &dh, &dl, &err), VC_OK);
    const double h = 1e-7;
    for (int var = 0; var < 2; var++) {
        double hb_p = hb + (var == 0 ? h : 0), lb_p = lb + (var == 1 ? h : 0);
        double hb_m = hb - (var == 0 ? h : 0), lb_m = lb - (var == 1 ? h : 0);
        assert_int_equal(vc_actuator_eval(p, hb_p, lb_p, &ap, NULL, NULL, &err), VC_OK);
        assert_int_equal(vc_actuator_eval(p, hb_m, lb_m, &am, NULL, NULL, &err), VC_OK);
        const double *fp = vc_actuator_fields(&ap), *fm = vc_actuator_fields(&am);
        const double *fa = vc_actuator_fields(&a);
        const double *g = vc_actuator_fields(var == 0 ? &dh : &dl);
        for (int k = 0; k < VC_ACTUATOR_NFIELDS; k++) {
            double fd = (fp[k] - fm[k]) / (2 * h);
            /* scale: the size of the value per unit length of the variable */
            double scale = fmax(fabs(g[k]), fabs(fa[k]) / fmax(hb, lb)) + 1e-300;
            if (fabs(fd - g[k]) / scale > 1e-6)
                fail_msg("d %s / d %s: exact %.10g, finite difference %.10g",
                         vc_actuator_field_name(k), var == 0 ? "h_b" : "l_b", g[k], fd);
        }
    }
}

static void test_derivatives(void **state)
{
    (void)state;
    vc_actuator_params p = paper_params();
    check_fd(&p, 0.0198, 0.0021);         /* fixed turns, auto magnet, circuit */
    p.turns = 0;
    p.turns_floor = 0;
    check_fd(&p, 0.0150, 0.0030);         /* continuous turns (the optimiser's case) */
    p.b_formula = VC_B_PAPER;
    check_fd(&p, 0.0300, 0.0015);
    p.magnet_thickness_m = 0.004;
    p.b_formula = VC_B_CIRCUIT;
    check_fd(&p, 0.0100, 0.0020);         /* fixed magnet */
    p.former_mass_kg = 0.01;
    p.flux_factor = 0.8;
    check_fd(&p, 0.0250, 0.0040);
    /* the underhung layout: support mass, magnets following the coil, centred window */
    p.magnet_thickness_m = 0;
    p.support_density_kg_per_m3 = 600;
    p.magnet_density_kg_per_m3 = 7500;
    p.magnet_gap_m = 0.003;
    p.stroke_m = 0.005;
    p.overhang_m = 0.001;
    p.centred = 1;
    check_fd(&p, 0.0200, 0.0030);         /* auto magnet height */
    p.magnet_height_m = 0.040;
    check_fd(&p, 0.0220, 0.0025);         /* fixed magnets, window = gap + h_m - h_b */
}

/* The underhung layout and the masses by hand, at h_b = 20 mm, l_b = 3 mm,
 * w = 14 mm, stroke 5 mm, overhang 1 mm, gap 3 mm, centred:
 *   h_m = 20 + 2 * 5 + 2 * 1 = 32 mm; window = 3 + 32 - 20 = 15 mm (the bundle
 *   clears each magnet end by (32 - 20) / 2 = 6 mm = stroke + overhang); the iron
 *   covering both magnets 2 * 32 + 3 = 67 mm
 *   l_turn = 2 (100 + 15 + 20) = 270 mm
 *   support = 600 kg/m3 * 20 * 3 mm2 * 270 mm = 600 * 6e-5 * 0.27 = 9.72 g
 *   D = (14 - 5) / 2 = 4.5 mm; magnets = 4 * 4.5 * 32 * 100 mm3 * 7500 kg/m3
 *     = 4 * 1.44e-5 m3 * 7500 = 0.432 kg
 * With fixed 30 mm magnets: window = 3 + 30 - 20 = 13 mm, underhang
 *   30 - 20 - 12 = -2 mm (the coil leaves the magnets' flat field). */
static void test_underhung_layout(void **state)
{
    (void)state;
    vc_actuator_params p = paper_params();
    p.support_density_kg_per_m3 = 600;
    p.magnet_density_kg_per_m3 = 7500;
    p.magnet_gap_m = 0.003;
    p.stroke_m = 0.005;
    p.overhang_m = 0.001;
    p.centred = 1;
    p.former_mass_kg = 0.005;
    vc_actuator a;
    vc_error err;
    assert_int_equal(vc_actuator_eval(&p, 0.020, 0.003, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.magnet_height_m, 0.032, 1e-12);
    CLOSE(a.window_m, 0.015, 1e-12);
    CLOSE(a.l_turn_m, 0.270, 1e-12);
    CLOSE(a.support_mass_kg, 9.72e-3, 1e-12);
    CLOSE(a.magnet_mass_kg, 0.432, 1e-12);
    CLOSE(a.mass_kg, a.mass_cu_kg + 9.72e-3 + 0.005, 1e-12);
    assert_true(fabs(a.underhang_m) < 1e-15);
    /* the layout functions (the one copy of the formulas) by the same hand figures,
     * and the evaluation's layout is theirs */
    CLOSE(vc_actuator_layout_magnet_height(0.020, 0.005, 0.001), 0.032, 1e-12);
    CLOSE(vc_actuator_layout_window(0.003, 0.032, 0.020), 0.015, 1e-12);
    CLOSE(vc_actuator_layout_iron_height(0.003, 0.032), 0.067, 1e-12);
    assert_true(a.magnet_height_m == vc_actuator_layout_magnet_height(0.020, 0.005, 0.001));
    assert_true(a.window_m == vc_actuator_layout_window(0.003, a.magnet_height_m, 0.020));
    p.magnet_height_m = 0.030;
    assert_int_equal(vc_actuator_eval(&p, 0.020, 0.003, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.window_m, 0.013, 1e-12);
    CLOSE(a.underhang_m, -0.002, 1e-9);
    /* a centred coil taller than gap + h_m has no window left */
    assert_int_equal(vc_actuator_eval(&p, 0.034, 0.003, &a, NULL, NULL, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "does not fit"));
}

/* The shipped design reproduces Table 2's presizing mass, 70 g at 19.8 x 2.1 mm
 * (copper 40.71 g by hand above, plus the support and the former). */
static void test_table2_mass(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    vc_actuator_params p;
    double hb, lb;
    vc_actuator_params_from_design(&df->d, &p, &hb, &lb);
    vc_actuator a;
    assert_int_equal(vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, &err), VC_OK);
    CLOSE(a.mass_cu_kg, 0.04071031, 1e-6);
    if (fabs(a.mass_kg - 0.070) > 0.005e-3)
        fail_msg("grand_key.ini coil mass %.5f g, Table 2: 70 g", a.mass_kg * 1e3);
    assert_true(a.support_mass_kg > 0 && df->d.coil.former_mass_kg > 0);
    vc_design_free(&df);
}

static void test_rejects_impossible(void **state)
{
    (void)state;
    vc_actuator_params p = paper_params();
    vc_actuator a;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_actuator_eval(&p, 0.0198, 0.012, &a, NULL, NULL, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no room for the magnets"));
    assert_int_equal(vc_actuator_eval(&p, -1e-3, 0.002, &a, NULL, NULL, &err), VC_ERR_INPUT);
    p.turns = 0;
    p.turns_floor = 1;
    p.wire_d_m = 2e-3;
    assert_int_equal(vc_actuator_eval(&p, 1e-3, 1e-3, &a, NULL, NULL, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "less than one turn"));
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_calculation),
        cmocka_unit_test(test_r_over_kf2_independent_of_turns),
        cmocka_unit_test(test_derivatives),
        cmocka_unit_test(test_rejects_impossible),
        cmocka_unit_test(test_underhung_layout),
        cmocka_unit_test(test_table2_mass),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
