/* test_round_actuator.c - the round coil's winding model (src/actuator/actuator_round.c):
 * its exact derivatives against central finite differences, its turns against the
 * FEM's count, and its refusals; the disc circuit's Bl: its derivatives against
 * central differences in each regime of the coil's overhang, Bl = B N 2 pi r_mean for
 * a coil inside the gap, and its Bl against the FEM's. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "actuator/actuator.h"
#include "core/consts.h"
#include "core/design.h"
#include "fem/fem.h"

static vc_design_file *load(const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/round_vca.ini", sets, n, &df, &err) != VC_OK)
        fail_msg("load: %s", err.msg);
    return df;
}

/* Every field's derivative with respect to depth and height against central
 * differences of step 1e-6 of the size (relative 1e-6: the fields are at most
 * quadratic in the sizes, so the central difference is exact to round-off),
 * for fixed turns and for the continuous fill. */
static void test_round_winding_derivatives(void **state)
{
    (void)state;
    const char *fixed[] = {"coil.turns=150"};
    for (int v = 0; v < 2; v++) {
        vc_design_file *df = load(v ? fixed : NULL, v);
        vc_error err;
        vc_error_clear(&err);
        double x[2] = {df->d.round.coil_depth_m, df->d.round.coil_height_m};
        vc_actuator_round a, g[2];
        assert_int_equal(vc_actuator_round_eval(&df->d, x[0], x[1], 1, &a, &g[0], &g[1], &err),
                         VC_OK);
        const int nf = (int)(sizeof a / sizeof(double));
        for (int k = 0; k < 2; k++) {
            double h = 1e-6 * x[k], xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]};
            xp[k] += h;
            xm[k] -= h;
            vc_actuator_round ap, am;
            assert_int_equal(vc_actuator_round_eval(&df->d, xp[0], xp[1], 1, &ap, NULL, NULL, &err),
                             VC_OK);
            assert_int_equal(vc_actuator_round_eval(&df->d, xm[0], xm[1], 1, &am, NULL, NULL, &err),
                             VC_OK);
            const double *P = (const double *)&ap, *M = (const double *)&am, *G = (const double *)&g[k];
            const double *A = (const double *)&a;
            for (int f = 0; f < nf; f++) {
                double fd = (P[f] - M[f]) / (2 * h);
                double scale = fabs(A[f]) / x[k] + 1e-30;
                if (fabs(fd - G[f]) > 1e-6 * scale)
                    fail_msg("%s turns: field %d d/d%s exact %.10g, finite difference %.10g",
                             v ? "fixed" : "fill", f, k ? "height" : "depth", G[f], fd);
            }
        }
        printf("# %s turns: N %.2f, R %.4f ohm (dR/ddepth %.4g ohm/mm, dR/dheight %.4g ohm/mm), "
               "mass %.3f g\n",
               v ? "fixed" : "fill", a.N, a.R_ohm, g[0].R_ohm * 1e-3, g[1].R_ohm * 1e-3,
               a.mass_kg * 1e3);
        if (v)
            assert_true(g[0].N == 0.0 && g[1].N == 0.0 && g[1].R_ohm == 0.0);
        else
            assert_true(g[0].N > 0 && g[1].N > 0);
        vc_design_free(&df);
    }
}

/* The whole turns are the FEM's (vc_fem_round_turns); R and the copper mass are
 * one wire: R / mass = rho(T) / (density A_wire^2); bad sizes are refused. */
static void test_round_winding_consistency(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    const vc_design *d = &df->d;
    vc_error err;
    vc_error_clear(&err);
    vc_actuator_round a;
    assert_int_equal(vc_actuator_round_eval(d, d->round.coil_depth_m, d->round.coil_height_m, 0,
                                            &a, NULL, NULL, &err),
                     VC_OK);
    assert_true(a.N == vc_fem_round_turns(d));
    double rho = d->wire.resistivity_ohm_m *
                 (1 + d->wire.temp_coeff_per_K * (d->coil.temperature_K - 293.15));
    double want = rho / (d->wire.density_kg_per_m3 * a.A_wire_m2 * a.A_wire_m2);
    assert_true(fabs(a.R_ohm / a.mass_cu_kg / want - 1) < 1e-12);
    assert_true(fabs(a.mass_kg - a.mass_cu_kg - d->coil.former_mass_kg) < 1e-15);
    assert_int_equal(vc_actuator_round_eval(d, 0.0, 1e-3, 0, &a, NULL, NULL, &err), VC_ERR_INPUT);
    assert_int_equal(vc_actuator_round_eval(d, 1e-6, 1e-6, 0, &a, NULL, NULL, &err), VC_ERR_INPUT);
    vc_design_free(&df);
}

/* The disc circuit at three coil heights: inside the gap (5 mm of the 6 mm pole face),
 * overhung into the side and top leakage paths (11 mm: 2.5 mm each side, past the top
 * paths' lowest apex g/2 = 2 mm), and beyond both (25 mm: past the magnet's 8 mm and the
 * top paths' highest apex 6 mm); fixed and fill turns. Central differences of step
 * 1e-6 of the size agree with the exact derivatives of Bl, Phi_link and B_gap to 1e-6
 * (relative to value / size). */
static void test_round_circuit_derivatives(void **state)
{
    (void)state;
    const char *fixed[] = {"coil.turns=150"};
    const double H[3] = {5e-3, 11e-3, 25e-3};
    for (int v = 0; v < 2; v++)
        for (int j = 0; j < 3; j++) {
            vc_design_file *df = load(v ? fixed : NULL, v);
            vc_error err;
            vc_error_clear(&err);
            double x[2] = {df->d.round.coil_depth_m, H[j]};
            vc_actuator_round w, wg[2];
            vc_actuator_round_circuit c, cg[2];
            assert_int_equal(vc_actuator_round_eval(&df->d, x[0], x[1], 1, &w, &wg[0], &wg[1], &err),
                             VC_OK);
            assert_int_equal(vc_actuator_round_circuit_eval(&df->d, x[0], x[1], &w, &wg[0], &wg[1],
                                                            &c, &cg[0], &cg[1], &err),
                             VC_OK);
            for (int k = 0; k < 2; k++) {
                double h = 1e-6 * x[k], xs[2][2] = {{x[0], x[1]}, {x[0], x[1]}};
                xs[0][k] += h;
                xs[1][k] -= h;
                vc_actuator_round_circuit cs[2];
                for (int s = 0; s < 2; s++) {
                    vc_actuator_round ws;
                    assert_int_equal(vc_actuator_round_eval(&df->d, xs[s][0], xs[s][1], 1, &ws,
                                                            NULL, NULL, &err),
                                     VC_OK);
                    assert_int_equal(vc_actuator_round_circuit_eval(&df->d, xs[s][0], xs[s][1],
                                                                    &ws, NULL, NULL, &cs[s],
                                                                    NULL, NULL, &err),
                                     VC_OK);
                }
                const double val[3] = {c.Bl_N_per_A, c.Phi_link_Wb, c.B_gap_T};
                const double ex[3] = {cg[k].Bl_N_per_A, cg[k].Phi_link_Wb, cg[k].B_gap_T};
                const double fd[3] = {(cs[0].Bl_N_per_A - cs[1].Bl_N_per_A) / (2 * h),
                                      (cs[0].Phi_link_Wb - cs[1].Phi_link_Wb) / (2 * h),
                                      (cs[0].B_gap_T - cs[1].B_gap_T) / (2 * h)};
                for (int f = 0; f < 3; f++)
                    if (fabs(fd[f] - ex[f]) > 1e-6 * fabs(val[f]) / x[k])
                        fail_msg("%s turns, H %g mm: field %d d/d%s exact %.10g, finite "
                                 "difference %.10g",
                                 v ? "fixed" : "fill", H[j] * 1e3, f, k ? "height" : "depth",
                                 ex[f], fd[f]);
            }
            if (j == 0) /* inside the gap: the textbook Bl = B N 2 pi r_mean */
                assert_true(fabs(c.Bl_N_per_A / (c.B_gap_T * w.N * 2 * VC_PI * w.r_mean_m) - 1) <
                            1e-12);
            assert_true(c.leakage_factor > 1.0);
            vc_design_free(&df);
        }
}

/* The circuit's Bl on round_vca against the FEM's (whole turns as the FEM counts):
 * two independent models of one device, within 10 %; and its refusals. */
static void test_round_circuit_vs_fem(void **state)
{
    (void)state;
    vc_design_file *df = load(NULL, 0);
    const vc_design *d = &df->d;
    vc_error err;
    vc_error_clear(&err);
    vc_actuator_round w;
    vc_actuator_round_circuit c;
    assert_int_equal(vc_actuator_round_eval(d, d->round.coil_depth_m, d->round.coil_height_m, 0,
                                            &w, NULL, NULL, &err),
                     VC_OK);
    assert_int_equal(vc_actuator_round_circuit_eval(d, d->round.coil_depth_m,
                                                    d->round.coil_height_m, &w, NULL, NULL, &c,
                                                    NULL, NULL, &err),
                     VC_OK);
    vc_fem_round_out o;
    assert_int_equal(vc_fem_round_solve(d, 0.0, 0, 0.0, &o, &err), VC_OK);
    printf("# circuit: mmf %.1f A, permeances magnet %.4g gap %.4g side %.4g top %.4g H, "
           "leakage factor %.3f, B_gap %.4f T at r_mean; Bl %.4f N/A vs FEM %.4f N/A (%+.2f %%)\n",
           c.mmf_A, c.P_magnet_H, c.P_gap_H, c.P_side_H, c.P_top_H, c.leakage_factor, c.B_gap_T,
           c.Bl_N_per_A, o.Kf_N_per_A, 100 * (c.Bl_N_per_A / o.Kf_N_per_A - 1));
    assert_true(fabs(c.Bl_N_per_A / o.Kf_N_per_A - 1) < 0.10);
    vc_design_free(&df);
    const char *ring[] = {"round.magnet=ring"};
    df = load(ring, 1);
    assert_int_equal(vc_actuator_round_circuit_eval(&df->d, 2e-3, 8e-3, &w, NULL, NULL, &c, NULL,
                                                    NULL, &err),
                     VC_ERR_INPUT);
    vc_design_free(&df);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_winding_derivatives),
        cmocka_unit_test(test_round_winding_consistency),
        cmocka_unit_test(test_round_circuit_derivatives),
        cmocka_unit_test(test_round_circuit_vs_fem),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
