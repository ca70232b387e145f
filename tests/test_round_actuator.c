/* test_round_actuator.c - the round coil's winding model (src/actuator/actuator_round.c):
 * its exact derivatives against central finite differences, its turns against the
 * FEM's count, and its refusals. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "actuator/actuator.h"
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_winding_derivatives),
        cmocka_unit_test(test_round_winding_consistency),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
