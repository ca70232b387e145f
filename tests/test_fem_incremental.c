/* test_fem_incremental.c - the incremental inductance dpsi/di of both kinds against
 * central differences of the flux linkage of nonlinear solves, the frozen secant
 * beside it, and linear iron (iron.mu_r) against a linear B-H table. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app.h"
#include "fem/fem.h"
#include "testutil.h"

static vc_design_file *load(const char *path, const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load(path, sets, n, &df, &err) != VC_OK)
        fail_msg("load %s: %s", path, err.msg);
    return df;
}

static void round_at(const vc_design *d, double x, double I, vc_fem_round_out *o)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_fem_round_solve(d, x, 0, I, o, &err) != VC_OK)
        fail_msg("round solve at %g mm, %g A: %s", x * 1e3, I, err.msg);
}

/* A saturated round design: round_msl.ini with the former 4 mm back plate of 1010 (its
 * bottom runs at 1.7-1.8 T; the figures are for it): at three
 * positions and at I0 = 0 and 3 A, L_incremental_H (one Jacobian step at the
 * coupled operating point) equals (psi(I0 + dI) - psi(I0 - dI)) / 2 dI of two
 * nonlinear solves within 0.5 % (the difference's truncation is O(dI^2)); the
 * frozen secant L_H, the coil alone with each element's H/B frozen, is above the
 * incremental at I0 = 0 by more than 5 %: in saturated iron the differential
 * permeability dB/dH is below the secant B/H, and the anisotropic dnu/dB^2 term
 * lowers it further along B, so the coil's own flux meets a larger reluctance. */
static void test_round_saturated(void **state)
{
    (void)state;
    const char *sat[] = {"round.cup_bottom=4mm", "iron.material=1010"};
    vc_design_file *df = load("data/designs/round_msl.ini", sat, 2);
    const double xs[3] = {-4e-3, 0.0, 4e-3}, I0s[2] = {0.0, 3.0}, dI = 0.1;
    for (int k = 0; k < 3; k++) {
        for (int j = 0; j < 2; j++) {
            vc_fem_round_out o, lo, hi;
            round_at(&df->d, xs[k], I0s[j], &o);
            round_at(&df->d, xs[k], I0s[j] - dI, &lo);
            round_at(&df->d, xs[k], I0s[j] + dI, &hi);
            double fd = (hi.psi_Wb - lo.psi_Wb) / (2 * dI);
            printf("# round_msl x %+.0f mm, I0 %.0f A: incremental %.5f mH, central difference "
                   "%.5f mH (%+.4f %%), frozen secant %.5f mH (%+.2f %%)\n",
                   xs[k] * 1e3, I0s[j], o.L_incremental_H * 1e3, fd * 1e3,
                   100 * (o.L_incremental_H / fd - 1), o.L_H * 1e3, 100 * (o.L_H / fd - 1));
            assert_true(fabs(o.L_incremental_H / fd - 1) < 5e-3);
            if (j == 0) {
                assert_true(o.L_H / o.L_incremental_H - 1 > 0.05);
                assert_true(o.L_incremental_0_H == o.L_incremental_H);
            } else {
                assert_true(fabs(o.L_incremental_0_H / lo.L_incremental_0_H - 1) < 1e-9);
            }
        }
    }
    vc_design_free(&df);
}

static void planar_at(const vc_design *d, double I, vc_fem_actuator_out *o)
{
    vc_fem_actuator_in in;
    vc_fem_design_opts fo;
    char iron[512];
    vc_error err;
    vc_error_clear(&err);
    vc_fem_design_opts_default(&fo);
    fo.symmetry = VC_SYM_HALF;
    fo.current_A = I;
    if (vc_fem_actuator_in_from_design(d, &fo, &in, iron, sizeof iron, &err) != VC_OK ||
        vc_fem_actuator_solve(&in, o, NULL, NULL, NULL, &err) != VC_OK)
        fail_msg("planar solve at %g A: %s", I, err.msg);
}

/* grand_key with 2 mm iron (the wall saturates: the gap field is 10 % down on
 * 12 mm), half model so that magnets and coil are solved together: at I0 = 0 and
 * at the design current, the incremental L equals the central difference of the
 * coupled flux linkage within 0.5 %; the secant is more than 3 % above it at 0. */
static void test_planar_saturated(void **state)
{
    (void)state;
    const char *sets[] = {"iron.thickness=2mm"};
    vc_design_file *df = load("data/designs/grand_key.ini", sets, 1);
    const double I0s[2] = {0.0, 0.954}, dI = 0.05;
    for (int j = 0; j < 2; j++) {
        vc_fem_actuator_out o, lo, hi;
        planar_at(&df->d, I0s[j], &o);
        planar_at(&df->d, I0s[j] - dI, &lo);
        planar_at(&df->d, I0s[j] + dI, &hi);
        double fd = (hi.flux_linkage_Wb - lo.flux_linkage_Wb) / (2 * dI);
        printf("# grand_key 2 mm iron, I0 %.3f A: incremental %.5f mH, central difference "
               "%.5f mH (%+.4f %%), frozen secant %.5f mH (%+.2f %%)\n",
               I0s[j], o.L_incremental_H * 1e3, fd * 1e3, 100 * (o.L_incremental_H / fd - 1),
               o.L_H * 1e3, 100 * (o.L_H / fd - 1));
        assert_true(fabs(o.L_incremental_H / fd - 1) < 5e-3);
        if (j == 0)
            assert_true(o.L_H / o.L_incremental_H - 1 > 0.03);
    }
    vc_design_free(&df);
}

/* Linear iron (iron.mu_r = 1000): the secant, the incremental and the central
 * difference are one number within 0.1 %, for both kinds (a linear problem's
 * psi(i) is affine, its Jacobian the stiffness itself). */
static void test_linear_all_agree(void **state)
{
    (void)state;
    const char *sets[] = {"iron.mu_r=1000"};
    vc_design_file *df = load("data/designs/round_msl.ini", sets, 1);
    vc_fem_round_out o, lo, hi;
    round_at(&df->d, 2e-3, 3.0, &o);
    round_at(&df->d, 2e-3, 2.9, &lo);
    round_at(&df->d, 2e-3, 3.1, &hi);
    double fd = (hi.psi_Wb - lo.psi_Wb) / 0.2;
    printf("# round_msl, mu_r 1000: incremental %.6f, secant %.6f, difference %.6f mH\n",
           o.L_incremental_H * 1e3, o.L_H * 1e3, fd * 1e3);
    assert_true(fabs(o.L_incremental_H / fd - 1) < 1e-3 && fabs(o.L_H / fd - 1) < 1e-3);
    vc_design_free(&df);
    df = load("data/designs/grand_key.ini", sets, 1);
    vc_fem_actuator_out p, plo, phi;
    planar_at(&df->d, 0.954, &p);
    planar_at(&df->d, 0.904, &plo);
    planar_at(&df->d, 1.004, &phi);
    fd = (phi.flux_linkage_Wb - plo.flux_linkage_Wb) / 0.1;
    printf("# grand_key, mu_r 1000: incremental %.6f, secant %.6f, difference %.6f mH\n",
           p.L_incremental_H * 1e3, p.L_H * 1e3, fd * 1e3);
    assert_true(fabs(p.L_incremental_H / fd - 1) < 1e-3 && fabs(p.L_H / fd - 1) < 1e-3);
    vc_design_free(&df);
}

/* iron.mu_r = 1000 against the B-H table B = 1000 mu0 H (points to 3 T; a Steffen
 * spline through collinear points is that line): the same field, gap field and L
 * to the solver's tolerance, on both kinds. The magnets are weakened (Br 0.6 T flat,
 * 0.15 T round)
 * so that no element reaches the table's end, past which the table bends to mu0.
 * mu_r = 200 gives a gap field 1 % apart (the check can fail). */
static void test_mu_r_is_a_linear_table(void **state)
{
    (void)state;
    char csv[4096];
    int n = snprintf(csv, sizeof csv, "H_A_per_m,B_T\n");
    for (int k = 0; k <= 12; k++)
        n += snprintf(csv + n, sizeof csv - (size_t)n, "%.17g,%.17g\n",
                      0.25 * k / (1000 * VC_FEM_MU0), 0.25 * k);
    char *path = vc_test_tmpfile(csv, ".csv");
    char mat[600];
    snprintf(mat, sizeof mat, "iron.material=%s", path);
    const char *designs[2] = {"data/designs/grand_key.ini", "data/designs/round_msl.ini"};
    const char *br[2] = {"magnet.br=0.6T", "magnet.br=0.15T"};
    for (int k = 0; k < 2; k++) {
        const char *lin[] = {"magnet.grade=", br[k], "iron.mu_r=1000"};
        const char *tab[] = {"magnet.grade=", br[k], mat};
        const char *other[] = {"magnet.grade=", br[k], "iron.mu_r=200"};
        vc_design_file *a = load(designs[k], lin, 3), *b = load(designs[k], tab, 3);
        vc_design_file *c = load(designs[k], other, 3);
        double Bg[3], L[3], Bmax = 0;
        vc_design_file *dfs[3] = {a, b, c};
        for (int j = 0; j < 3; j++) {
            if (k == 0) {
                vc_fem_actuator_out o;
                planar_at(&dfs[j]->d, 0.5, &o);
                Bg[j] = o.B_gap_mean_T, L[j] = o.L_incremental_H;
                Bmax = fmax(Bmax, o.B_iron_max_T);
            } else {
                vc_fem_round_out o;
                round_at(&dfs[j]->d, 0.0, 0.5, &o);
                Bg[j] = o.B_gap_mean_T, L[j] = o.L_incremental_H;
                Bmax = fmax(Bmax, o.B_iron_max_T);
            }
        }
        printf("# %s: mu_r 1000 %.9f T %.9f mH; table %.9f T %.9f mH; mu_r 200 %.6f T %.6f mH "
               "(iron peak %.2f T)\n",
               designs[k], Bg[0], L[0] * 1e3, Bg[1], L[1] * 1e3, Bg[2], L[2] * 1e3, Bmax);
        assert_true(Bmax < 3.0);
        assert_true(vc_test_reldiff(Bg[0], Bg[1]) < 1e-7 && vc_test_reldiff(L[0], L[1]) < 1e-7);
        assert_true(vc_test_reldiff(Bg[0], Bg[2]) > 5e-3);
        vc_design_free(&a);
        vc_design_free(&b);
        vc_design_free(&c);
    }
    unlink(path);
    free(path);
}

/* `vcoil fem` in the quarter model at a current: the quarter superposes the coil on the
 * magnets' field, so dpsi/di at the current comes from the half model's coupled solve
 * (SPEC: L_incremental_H at the solve's --current): it equals the half model's at the
 * same current, and differs from the quarter's at 0 A (2 mm iron, 0.954 A: the
 * current's own field moves the operating point by 3.7e-5 of L with the 22 mm magnets,
 * 1.6e-4 with 20 mm; the same mesh, so not noise). */
static void test_quarter_at_current(void **state)
{
    (void)state;
    /* the coil at the field's centre, where the quarter model holds it */
    const char *sets[] = {"iron.thickness=2mm", "coil.rest_offset=0"};
    vc_design_file *df = load("data/designs/grand_key.ini", sets, 2);
    vc_app_fem_opts o;
    vc_app_fem_opts_default(&o);
    vc_app_fem_result *q = malloc(sizeof *q), *h = malloc(sizeof *h), *z = malloc(sizeof *z);
    vc_error err;
    vc_error_clear(&err);
    o.current_A = 0.954;
    if (vc_app_fem(&df->d, &o, q, &err) != VC_OK)
        fail_msg("quarter: %s", err.msg);
    o.symmetry = (int)VC_SYM_HALF;
    if (vc_app_fem(&df->d, &o, h, &err) != VC_OK)
        fail_msg("half: %s", err.msg);
    o.symmetry = -1;
    o.current_A = 0.0;
    if (vc_app_fem(&df->d, &o, z, &err) != VC_OK)
        fail_msg("quarter at 0 A: %s", err.msg);
    printf("# quarter at 0.954 A: L_incremental %.6f mH, half %.6f mH, quarter at 0 A %.6f mH\n",
           q->out.L_incremental_H * 1e3, h->out.L_incremental_H * 1e3, z->out.L_incremental_H * 1e3);
    assert_int_equal((int)q->in.geom.symmetry, (int)VC_SYM_QUARTER);
    assert_true(fabs(q->out.L_incremental_H / h->out.L_incremental_H - 1) < 1e-12);
    assert_true(fabs(q->out.L_incremental_H / z->out.L_incremental_H - 1) > 1e-5);
    assert_true(fabs(q->out.L_incremental_total_H - q->out.L_incremental_H - q->out.L_end_H) < 1e-15);
    free(q);
    free(h);
    free(z);
    vc_design_free(&df);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_saturated),
        cmocka_unit_test(test_planar_saturated),
        cmocka_unit_test(test_linear_all_agree),
        cmocka_unit_test(test_mu_r_is_a_linear_table),
        cmocka_unit_test(test_quarter_at_current),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
